"""The coupling's physics kernel: contact kinematics, normal force, creep-force dispatch.

:func:`kernel` adds the wheel-rail forces of every wheelset to ``qfrc`` from the state
(``qpos``, ``qvel``) and the parameters packed in ``userdata`` (:mod:`sim.coupling.layout`).
Per wheelset :func:`_wheelset_state` fills a state record ``st[W_*]``; per contact point
:func:`_table_point` (the table's two slots per wheel) or :func:`_hidden_point` (a point the
slots hide) fills a point record ``pt[C_*]``, and :func:`_contact` turns the two into the
point's wrench: normal force (:func:`_normal_force`), creepages, and the creep forces of the
scene's method (:func:`creep_totals`, the one dispatch on the method id).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import suspension as _susp
from .._rotation import quat2mat
from .layout import (H_CHI, H_CONTACT, H_DY, H_ESTAR, H_FAIL, H_FAIL_CALL, H_FAIL_INFO, H_FLEX,
                     H_FNREF, H_G, H_HID_EDGE, H_HWIN, H_MARCH, H_METHOD, H_MU, H_MX, H_MY, H_N, H_NCALL,
                     H_NH_FALLBACK, H_NH_M, H_NH_NE, H_NU, H_NWS, H_OFF_DATA, H_OFF_HID, H_OFF_HNX, H_OFF_MEMO,
                     H_OFF_LANES,
                     MEMO_DOF,
                     H_OFF_HZ, H_OFF_NH, H_OFF_OUT, H_OFF_POSE, H_OFF_SCR, H_OFF_SUSP,
                     H_OFF_XTAB, H_OFF_XWS, H_R0, H_STATUS, H_V, H_VMIN, H_XFTOL, H_XWARM, H_Y0, MAX_WS,
                     NOUT, O_A, XTAB_HEAD,
                     O_B, O_DELTA, O_ETA, O_FN, O_FX, O_FY, O_GAMMA, O_MZ, O_PHI, O_PX, O_PY,
                     O_PZ, O_R, O_XI, O_YR, WS_BASE, WS_LEN, _xws)
from wheelrail.kernels import (EPSILON_KP, F_A, F_B, F_BRANCH, F_DR, F_GAMMA, F_GAP, F_YR,
                               F_YW, F_ZW, GAP_PRESENT, M_EXACT, M_EXACT_TABLE, M_FASTSIM,
                               M_FASTSIM_ELLIPTIC, M_LINEAR, exact_table_totals,
                               fastsim_totals_march, M_FASTSIM_MODIFIED, M_POLACH, M_FASTRIP,
                               polach_totals, fastrip_totals,
                               M_NONE, NFIELD, NPOSE, P_ROLL0, P_Z0, hertz_ab,
                               LANE_ROWS, fastsim_totals_ws,
                               linear_totals, lookup, penetration_cs, yaw_lead_cs)
from wheelrail.kernels import FASTSIM_MODIFIED_CODES
from wheelrail.kernels import exact_totals as _exact_totals
from wheelrail.kernels import exact_totals_ws as _exact_totals_ws
from wheelrail.nonhertz import table as _nht

_FM_BOUND, _FM_FLEX, _FM_MARCH = FASTSIM_MODIFIED_CODES

#: wheelset state record ``st[W_*]``: centre, cos/sin of the yaw, roll, yaw, centre velocity
#: (x with the running speed), angular velocity (world), 1.0 if creep forces apply (method not
#: "none", speed above v_min), table coordinate t = (y - y0)/dy, its lower node and weight
(W_CX, W_CY, W_CZ, W_COSPSI, W_SINPSI, W_ROLL, W_PSI, W_VX, W_VY, W_VZ, W_WX, W_WY, W_WZ,
 W_TANG, W_T, W_I0, W_WGT, W_COSROLL, W_SINROLL) = range(19)
NWSTATE = 19
#: contact point record ``pt[C_*]``: contact angle, wheel point (y, z) about the centre, rolling
#: radius, rail point y, approach, Hertz (a, b, delta) at fn_ref, gap-table entries e0, e1 and
#: e1's weight (-1, -1, 0 without a gap table), cosine and sine of the contact angle
(C_GAMMA, C_YW, C_ZW, C_R, C_YR, C_DELTA, C_AREF, C_BREF, C_DREF, C_E0, C_E1, C_EW, C_CG,
 C_SG) = range(14)
NPOINT = 14


@njit(cache=True, error_model="numpy")
def _node_penetration(s, k, j, data, pose, y0, dy, y, z, roll, ncs):
    """Penetration of node ``j``'s contact point (slot ``k``) at the actual pose (y, z, roll).

    Linearised about that node's own rigid-contact pose (y_j, z0_j, roll0_j): the lateral shift
    ``y - y_j`` moves the wheel point by dY, which adds ``-n_y (y - y_j)`` to
    :func:`wheelrail.kernels.penetration` (n_y = -sin(gamma) left, +sin(gamma) right).
    """
    sg = ncs[s, k, 1, j]
    ny = -sg if s == 0 else sg
    return (penetration_cs(s, data[s, k, F_GAP, j], ncs[s, k, 0, j], sg, data[s, k, F_YW, j],
                           data[s, k, F_ZW, j], pose[P_Z0, j], pose[P_ROLL0, j], z, roll)
            - ny * (y - (y0 + j * dy)))


@njit(cache=True)
def node_cos_sin(data):
    """``ncs[s, k, (cos, sin), j]`` of each table node's contact angle (the hidden-point search's
    and the nodes' penetrations, :func:`_node_penetration`), computed once per table."""
    n = data.shape[3]
    ncs = np.zeros((2, 2, 2, n))
    for s in range(2):
        for k in range(2):
            for j in range(n):
                ncs[s, k, 0, j] = math.cos(data[s, k, F_GAMMA, j])
                ncs[s, k, 1, j] = math.sin(data[s, k, F_GAMMA, j])
    return ncs


@njit(cache=True)
def hidden_candidates(data, hwin):
    """``hnx[s, k, d, j]``: for wheel ``s``, slot ``k`` and node ``j`` the first node on side
    ``d`` (0: towards lower y, 1: higher) within ``hwin`` nodes that holds a point of another
    branch than node ``j``'s (any point when ``j`` holds none), or -1: the search of
    :func:`_hidden_node`, which depends on the table only, done once for every node."""
    n = data.shape[3]
    hnx = -np.ones((2, 2, 2, n))
    for s in range(2):
        for k in range(2):
            for jn in range(n):
                b = data[s, k, F_BRANCH, jn] if data[s, k, F_GAP, jn] < GAP_PRESENT else -1.0
                for d in range(2):
                    dirn = 2 * d - 1
                    j = jn + dirn
                    steps = 0
                    while 0 <= j < n and steps < hwin:
                        if data[s, k, F_GAP, j] < GAP_PRESENT and data[s, k, F_BRANCH, j] != b:
                            break
                        j += dirn
                        steps += 1
                    if 0 <= j < n and steps < hwin:
                        hnx[s, k, d, jn] = j
    return hnx


@njit(cache=True, error_model="numpy")
def _hidden_node(s, data, pose, y0, dy, y, z, roll, tab, i0, wgt, hwin, hnx, ncs):
    """The deepest contact point of wheel ``s`` that the table's two slots do not show at ``y``.

    A table keeps two points per wheel (tread, flange). Across a contact jump a slot switches
    branch (e.g. flange root -> flange at the S1002/60E1 gauge corner), and near the flange the
    rigid-contact pose changes fast with y (the flange climb: the right wheel rises ~20x the
    lateral shift), so the actual pose sits far below the rigid pose read at y: the point of the
    branch on the other side of the switch then overlaps (by 100-250 um in the S1002 runs above
    130 km/h) while the table shows only the other branch; without this search it would appear
    at once when y crosses the switch (force spikes of 0.3-0.9 MN). This takes, in each slot and on both sides of the nearer node, the first node of
    another branch within ``hwin`` nodes (:func:`hidden_candidates`, tabulated once per table), evaluates that point's penetration at the actual pose about its own node
    (:func:`_node_penetration`) and returns ``(j, k, delta, edge)`` of the deepest positive one
    that is not a point already shown (|yw| differing by > 1 mm from the shown points', and not
    the point the other slot holds at the node before ``j``), or ``(-1, -1, 0, False)``;
    ``edge``: that point lies on the window's last node, so one node further on it leaves the
    search while it may still overlap (the window is then too short for this load or profile:
    the caller counts it, :func:`sim.coupling.hidden_edge_hits`).

    The search range must reach as far as such a point can overlap, or its load vanishes at the
    range's edge: at the S1002/60E1 centre jump (the tread point leaves the table at
    y = 0.31 mm, the flange-root point enters at 0.08 mm, tread gaps of 2.7 / 5.4 um) the
    tread point's gap at the rigid pose is still 22 um at y = 0.8 mm and reaches the static
    approach (~55 um) only at ~1.5 mm (:mod:`wheelrail.geometry`'s gap along the wheel, which
    the linearised penetration here follows to ~1 um); a 0.5 mm range drops 17-30 kN of a
    31.5 kN wheel load within one time step there (tests/sim/test_wheel_load.py).
    """
    jn = i0 if wgt < 0.5 else i0 + 1
    best_j = -1
    best_k = -1
    best_d = 0.0
    best_edge = False
    for k in range(2):
        for d in range(2):
            j = int(hnx[s, k, d, jn])
            if j < 0:
                continue
            dirn = 2 * d - 1
            steps = (j - jn) * dirn - 1
            ywj = data[s, k, F_YW, j]
            shown = False
            for kk in range(2):
                if tab[s, kk, F_GAP] < GAP_PRESENT and abs(tab[s, kk, F_YW] - ywj) < 1e-3:
                    shown = True
            # the same point carried by the other slot up to node j (the table moves a point
            # between its slots where a third one appears, e.g. the flange root at y = 4.2 mm
            # on S1002/60E1): shown, or found by that slot's own search; never twice
            jp = j - dirn
            if (data[s, 1 - k, F_GAP, jp] < GAP_PRESENT
                    and abs(data[s, 1 - k, F_YW, jp] - ywj) < 1e-3):
                shown = True
            if shown:
                continue
            dl = _node_penetration(s, k, j, data, pose, y0, dy, y, z, roll, ncs)
            if dl > best_d:
                best_d = dl
                best_j = j
                best_k = k
                best_edge = steps == hwin - 1
    return best_j, best_k, best_d, best_edge


@njit(cache=True, inline="always")
def _lanes_ws(ud, my):
    """View of FASTSIM's workspace (``H_OFF_LANES``, LANE_ROWS x my) for
    :func:`wheelrail.kernels.fastsim_totals_ws`."""
    o = int(ud[H_OFF_LANES])
    return ud[o:o + LANE_ROWS * my].reshape((LANE_ROWS, my))


@njit(cache=True, inline="always")
def _add6(fx, fy, fz, mx, my, mz, f6):
    """Wrench sum: (F, M) + f6."""
    return fx + f6[0], fy + f6[1], fz + f6[2], mx + f6[3], my + f6[4], mz + f6[5]


# ---- one contact point ---------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always")
def creep_totals(ud, slot, warm, a, b, fn, xi, eta, phi):
    """``(fx, fy, mz)`` of the scene's creep-force method (``ud[H_METHOD]``, an id of
    :data:`wheelrail.kernels.CREEP_METHODS`) on a Hertzian patch (a, b) under ``fn``.

    Method "exact" warm-starts from contact slot ``slot``'s workspace when ``warm`` and
    :func:`sim.coupling.pack` enabled it (``exact_warm``); NaN when it does not converge.
    """
    method = int(ud[H_METHOD])
    mu = ud[H_MU]
    G = ud[H_G]
    nu = ud[H_NU]
    mx = int(ud[H_MX])
    my = int(ud[H_MY])
    if method == M_LINEAR:
        return linear_totals(a, b, xi, eta, phi, G, nu)
    if method == M_FASTSIM or method == M_FASTSIM_ELLIPTIC:
        bound = 0 if method == M_FASTSIM else 1
        if ud[H_MARCH] > 0.0:
            return fastsim_totals_march(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound,
                                        int(ud[H_FLEX]), 1)
        return fastsim_totals_ws(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, int(ud[H_FLEX]),
                                 _lanes_ws(ud, my))
    if method == M_EXACT:
        if warm and ud[H_XWARM] > 0.0 and ud[H_OFF_XWS] > 0.0:
            pn_, px_, py_, DX_, DF_, Mt_, st_, W_ = _xws(ud, slot, mx, my)
            return _exact_totals_ws(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, pn_, px_, py_,
                                    DX_, DF_, Mt_, st_, W_, ud[H_XFTOL])
        return _exact_totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my)
    if method == M_EXACT_TABLE:
        coef, ccoef, meta = _xtab(ud)
        return exact_table_totals(coef, ccoef, meta, a, b, fn, xi, eta, phi, mu, G, nu)
    if method == M_FASTSIM_MODIFIED:
        return fastsim_totals_march(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, _FM_BOUND,
                                    _FM_FLEX, _FM_MARCH)
    if method == M_POLACH:
        return polach_totals(a, b, fn, xi, eta, phi, mu, G, nu)
    if method == M_FASTRIP:
        return fastrip_totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my)
    if method == M_NONE:
        return 0.0, 0.0, 0.0
    return math.nan, math.nan, math.nan          # an id without a branch: the run stops


@njit(cache=True, inline="always")
def _xtab(ud):
    """Views ``coef, ccoef, meta`` of method "exact-table"'s block (layout.xtab_block)."""
    o = int(ud[H_OFF_XTAB])
    c = (int(ud[o]), int(ud[o + 1]), int(ud[o + 2]), int(ud[o + 3]), int(ud[o + 4]))
    n0 = c[0] * c[1] * c[2] * c[3] * c[4]
    k0, k1 = int(ud[o + 5]), int(ud[o + 6])
    b0 = o + XTAB_HEAD
    coef = ud[b0:b0 + n0].reshape(c)
    ccoef = ud[b0 + n0:b0 + n0 + k0 * k1].reshape((k0, k1))
    meta = ud[b0 + n0 + k0 * k1:b0 + n0 + k0 * k1 + int(ud[o + 7])]
    return coef, ccoef, meta


@njit(cache=True, error_model="numpy", inline="always")
def _normal_force(ud, pt, ddelta, nhg, nhs):
    """``(fn, gap)``: the normal force at the point's approach with Hunt-Crossley damping,
    ``fn = fk (1 + chi d(delta)/dt)``, and whether the gap method gave ``fk``.

    ``fk`` is the gap method's (:data:`sim.coupling.CONTACTS` id > 0, blended between the
    entries ``e0, e1`` so that it is continuous in y) or Hertz's exact power law
    ``fn_ref (delta/delta_ref)^1.5``; a gap method that finds no patch within the sampled gap
    falls back to Hertz (counted in ``H_NH_FALLBACK``).
    """
    delta = pt[C_DELTA]
    cm = int(ud[H_CONTACT])
    e0 = int(pt[C_E0])
    e1 = int(pt[C_E1])
    ew = pt[C_EW]
    Es = ud[H_ESTAR]
    my = int(ud[H_MY])
    gapm = cm > 0 and e0 >= 0
    fk = 0.0
    if gapm:
        f0, st0 = _nht.normal_force(nhg, nhs, e0, cm, delta, Es, my, EPSILON_KP)
        fk = f0
        st1 = 1
        if e1 != e0 and ew > 0.0:
            f1, st1 = _nht.normal_force(nhg, nhs, e1, cm, delta, Es, my, EPSILON_KP)
            fk = (1.0 - ew) * f0 + ew * f1
        if st0 < 0 or st1 < 0:
            gapm = False               # beyond the sampled gap: Hertz here, counted
            ud[H_NH_FALLBACK] += 1.0
    if not gapm:
        q = delta / pt[C_DREF]
        fk = ud[H_FNREF] * q * math.sqrt(q)
    return fk * (1.0 + ud[H_CHI] * ddelta), gapm


@njit(cache=True, error_model="numpy", inline="always")
def _gap_totals(ud, nhg, nhs, en, fn, delta, xi, eta, phi):
    """The gap method's ``(fx, fy, mz, a, b)`` (its FASTSIM strips) on gap-table entry ``en``."""
    G = ud[H_G]
    nu = ud[H_NU]
    t6 = _nht.totals(nhg, nhs, en, int(ud[H_CONTACT]), fn, xi, eta, phi, ud[H_MU],
                     2 * G * (1 + nu), nu, int(ud[H_MX]), int(ud[H_MY]), 1.2 * delta, EPSILON_KP)
    return t6[0], t6[1], t6[2], t6[4], t6[5]


@njit(cache=True)
def _flag_failure(ud, o, w, s, k, a, b, fn, xi, eta, phi):
    """A creep-force method failed (exact: not converged, NaN by contract): count it (sticky,
    the first case's inputs kept) and mark the point's force outputs NaN."""
    if ud[H_FAIL] == 0.0:
        ud[H_FAIL_CALL] = ud[H_NCALL]
        fi = H_FAIL_INFO
        ud[fi] = w
        ud[fi + 1] = s
        ud[fi + 2] = k
        ud[fi + 3] = a
        ud[fi + 4] = b
        ud[fi + 5] = fn
        ud[fi + 6] = xi
        ud[fi + 7] = eta
        ud[fi + 8] = phi
    ud[H_FAIL] += 1.0
    o[O_FX] = math.nan
    o[O_FY] = math.nan
    o[O_MZ] = math.nan


@njit(cache=True, error_model="numpy")
def _contact(o, ud, w, s, k, slot, warm, st, pt, nhg, nhs):
    """One contact point of wheelset ``w`` (state ``st``), wheel ``s``, slot ``k`` (point
    ``pt``): outputs into ``o``; returns its wrench on the wheelset (F, M about the centre).

    Creepages from the wheel's material velocity at the point in the contact frame
    (docs/conventions.md): ``xi = v.x / V``, ``eta = v.y / V``, ``phi = w.n / V``. A method
    that returns a non-finite force applies no tangential force (:func:`_flag_failure`).
    """
    gam = pt[C_GAMMA]
    yw = pt[C_YW]
    r = pt[C_R]
    delta = pt[C_DELTA]
    o[O_GAMMA] = gam
    o[O_R] = r
    o[O_YR] = pt[C_YR]
    o[O_DELTA] = delta
    # contact point relative to the wheelset centre (track axes, yawed): the axle's
    # yaw moves it by -yw sin(psi); a yawed wheel touches the prismatic rail ahead
    # of (left) or behind its lowest point by the first-order lead r psi sin(gamma) /
    # cos(delta_w) (wheelrail.kernels.yaw_lead; ~1 m x psi at the flange)
    sg = pt[C_SG]
    cg = pt[C_CG]
    rx = -st[W_SINPSI] * yw + yaw_lead_cs(s, r, cg, sg, st[W_COSROLL], st[W_SINROLL], st[W_PSI])
    ry = st[W_COSPSI] * yw
    rz = pt[C_ZW]
    o[O_PX] = st[W_CX] + rx
    o[O_PY] = st[W_CY] + ry
    o[O_PZ] = st[W_CZ] + rz
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ny = -sg if s == 0 else sg
    nz = cg
    # contact frame: x = track X, n = (0, ny, nz), y = n x x = (0, nz, -ny)
    # material velocity of the wheel at the contact point
    wx = st[W_WX]
    wy = st[W_WY]
    wz = st[W_WZ]
    vpx = st[W_VX] + (wy * rz - wz * ry)
    vpy = st[W_VY] + (wz * rx - wx * rz)
    vpz = st[W_VZ] + (wx * ry - wy * rx)
    fn, gapm = _normal_force(ud, pt, -(vpy * ny + vpz * nz), nhg, nhs)
    if fn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    sc = np.cbrt(fn / ud[H_FNREF])
    a = pt[C_AREF] * sc
    b = pt[C_BREF] * sc
    en = int(pt[C_E0]) if pt[C_EW] < 0.5 else int(pt[C_E1])
    tangential = st[W_TANG] > 0.0
    if gapm and not tangential:
        # patch size only (no creep forces)
        t5 = _gap_totals(ud, nhg, nhs, en, fn, delta, 0.0, 0.0, 0.0)
        if math.isfinite(t5[3]):
            a = t5[3]
            b = t5[4]
    fx = 0.0
    fy = 0.0
    mz = 0.0
    xi = 0.0
    eta = 0.0
    phi = 0.0
    if tangential:
        Vr = st[W_VX]
        xi = vpx / Vr
        eta = (vpy * nz - vpz * ny) / Vr
        phi = (wy * ny + wz * nz) / Vr
        if gapm:
            fx, fy, mz, ag, bg = _gap_totals(ud, nhg, nhs, en, fn, delta, xi, eta, phi)
            if math.isfinite(fx) and math.isfinite(ag):
                a = ag
                b = bg
            else:
                # the method found no patch for this force within the sampled gap: Hertz +
                # FASTSIM here (counted, sim.runner reports it)
                ud[H_NH_FALLBACK] += 1.0
                my = int(ud[H_MY])
                fx, fy, mz = fastsim_totals_ws(a, b, fn, xi, eta, phi, ud[H_MU], ud[H_G], ud[H_NU],
                                               int(ud[H_MX]), my, 0, int(ud[H_FLEX]),
                                               _lanes_ws(ud, my))
        else:
            fx, fy, mz = creep_totals(ud, slot, warm, a, b, fn, xi, eta, phi)
        if not (math.isfinite(fx) and math.isfinite(fy) and math.isfinite(mz)):
            # never let a failed solve reach the dynamics silently; the runner stops
            _flag_failure(ud, o, w, s, k, a, b, fn, xi, eta, phi)
            fx = 0.0
            fy = 0.0
            mz = 0.0
    o[O_A] = a
    o[O_B] = b
    o[O_FN] = fn
    o[O_XI] = xi
    o[O_ETA] = eta
    o[O_PHI] = phi
    if math.isfinite(o[O_FX]):   # (NaN left by a failed method stays)
        o[O_FX] = fx
        o[O_FY] = fy
        o[O_MZ] = mz
    # force on the wheel, world axes
    fwx = fx
    fwy = fy * nz + fn * ny
    fwz = -fy * ny + fn * nz
    return (fwx, fwy, fwz, ry * fwz - rz * fwy, rz * fwx - rx * fwz + mz * ny,
            rx * fwy - ry * fwx + mz * nz)


# ---- the points of a wheel -----------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always")
def _table_point(ud, s, k, data, pose, hz, tab, tpose, emap, nhs, st, pt):
    """Fill ``pt`` with slot ``k`` of wheel ``s`` as the table gives it at the wheelset's y.

    Where the slot's two bracketing nodes belong to one branch: the interpolated point
    (``tab``) and its penetration against the interpolated rigid pose, Hertz blended. Otherwise
    (a contact appearing or jumping) the lookup returned the nearer node as it is: its point's
    penetration about that node's own pose (:func:`_node_penetration`; the pose interpolated
    towards the other branch's can differ by far more than the elastic approach near the
    flange), continuous with the hidden-point evaluation across the switch, and its Hertz values
    unblended.
    """
    i0 = int(st[W_I0])
    wgt = st[W_WGT]
    gap = tab[s, k, F_GAP]
    gam = tab[s, k, F_GAMMA]
    cg = math.cos(gam)
    sg = math.sin(gam)
    h0 = hz[s, k, 2, i0]
    h1 = hz[s, k, 2, i0 + 1]
    jn = i0 if wgt < 0.5 else i0 + 1     # nearer node (lookup's rule)
    same = (data[s, k, F_GAP, i0] < GAP_PRESENT and data[s, k, F_GAP, i0 + 1] < GAP_PRESENT
            and data[s, k, F_BRANCH, i0] == data[s, k, F_BRANCH, i0 + 1])
    if same:
        delta = penetration_cs(s, gap, cg, sg, tab[s, k, F_YW], tab[s, k, F_ZW], tpose[P_Z0],
                               tpose[P_ROLL0], st[W_CZ], st[W_ROLL])
    else:
        delta = _node_penetration(s, k, jn, data, pose, ud[H_Y0], ud[H_DY], st[W_CY], st[W_CZ],
                                  st[W_ROLL], _node_cs(ud, data))
    if h0 > 0.0 and h1 > 0.0 and same:
        aref = (1.0 - wgt) * hz[s, k, 0, i0] + wgt * hz[s, k, 0, i0 + 1]
        bref = (1.0 - wgt) * hz[s, k, 1, i0] + wgt * hz[s, k, 1, i0 + 1]
        dref = (1.0 - wgt) * h0 + wgt * h1
    elif hz[s, k, 2, jn] > 0.0:
        aref = hz[s, k, 0, jn]
        bref = hz[s, k, 1, jn]
        dref = hz[s, k, 2, jn]
    else:
        aref, bref, p0ref, dref = hertz_ab(tab[s, k, F_A], tab[s, k, F_B], ud[H_FNREF],
                                           ud[H_ESTAR])
    e0 = -1
    e1 = -1
    ew = 0.0
    if int(ud[H_CONTACT]) > 0:
        e0, e1, ew = _nht.entry_pair(emap, nhs, s, k, jn, st[W_T])
    pt[C_GAMMA] = gam
    pt[C_CG] = cg
    pt[C_SG] = sg
    pt[C_YW] = tab[s, k, F_YW]
    pt[C_ZW] = tab[s, k, F_ZW]
    pt[C_R] = ud[H_R0] + tab[s, k, F_DR]
    pt[C_YR] = tab[s, k, F_YR]
    pt[C_DELTA] = delta
    pt[C_AREF] = aref
    pt[C_BREF] = bref
    pt[C_DREF] = dref
    pt[C_E0] = e0
    pt[C_E1] = e1
    pt[C_EW] = ew


@njit(cache=True, inline="always")
def _node_cs(ud, data):
    """View ``ncs[s, k, (cos, sin), j]`` (:func:`node_cos_sin`), kept after the hidden-point
    search's candidates (``H_OFF_HNX``)."""
    n = data.shape[3]
    o = int(ud[H_OFF_HNX]) + 8 * n
    return ud[o:o + 8 * n].reshape((2, 2, 2, n))


@njit(cache=True, error_model="numpy", inline="always")
def _hidden_point(ud, s, data, pose, hz, tab, emap, nhs, st, pt):
    """Fill ``pt`` with the point of wheel ``s`` that the table's two slots hide
    (:func:`_hidden_node`, searched ``H_HWIN`` nodes each side); returns its slot, or -1 if
    there is none (or the search is off)."""
    hwin = int(ud[H_HWIN])
    if hwin <= 0:
        return -1
    o = int(ud[H_OFF_HNX])
    hnx = ud[o:o + 8 * data.shape[3]].reshape((2, 2, 2, data.shape[3]))
    ncs = _node_cs(ud, data)
    jh, kh, dh, edge = _hidden_node(s, data, pose, ud[H_Y0], ud[H_DY], st[W_CY], st[W_CZ],
                                    st[W_ROLL], tab, int(st[W_I0]), st[W_WGT], hwin, hnx, ncs)
    if edge:
        ud[H_HID_EDGE] += 1.0
    if jh < 0:
        return -1
    eh = -1
    if int(ud[H_CONTACT]) > 0:
        # at a node (t = jh) the pair's first entry is that node's own
        eh = _nht.entry_pair(emap, nhs, s, kh, jh, float(jh))[0]
    pt[C_GAMMA] = data[s, kh, F_GAMMA, jh]
    pt[C_CG] = ncs[s, kh, 0, jh]
    pt[C_SG] = ncs[s, kh, 1, jh]
    pt[C_YW] = data[s, kh, F_YW, jh]
    pt[C_ZW] = data[s, kh, F_ZW, jh]
    pt[C_R] = ud[H_R0] + data[s, kh, F_DR, jh]
    pt[C_YR] = data[s, kh, F_YR, jh]
    pt[C_DELTA] = dh
    pt[C_AREF] = hz[s, kh, 0, jh]
    pt[C_BREF] = hz[s, kh, 1, jh]
    pt[C_DREF] = hz[s, kh, 2, jh]
    pt[C_E0] = eh
    pt[C_E1] = eh
    pt[C_EW] = 0.0
    return kh


# ---- the wheelsets -------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always")
def _views(ud):
    """The table blocks of ``ud``: ``data, pose, out, tab, tpose, hz, hid``."""
    n = int(ud[H_N])
    o_data = int(ud[H_OFF_DATA])
    o_pose = int(ud[H_OFF_POSE])
    o_out = int(ud[H_OFF_OUT])
    o_scr = int(ud[H_OFF_SCR])
    o_hz = int(ud[H_OFF_HZ])
    o_hid = int(ud[H_OFF_HID])
    data = ud[o_data:o_data + 4 * NFIELD * n].reshape((2, 2, NFIELD, n))
    pose = ud[o_pose:o_pose + NPOSE * n].reshape((NPOSE, n))
    outc = ud[o_out:o_out + MAX_WS * 4 * NOUT].reshape((MAX_WS, 2, 2, NOUT))
    tab = ud[o_scr:o_scr + 4 * NFIELD].reshape((2, 2, NFIELD))
    tpose = ud[o_scr + 4 * NFIELD:o_scr + 4 * NFIELD + NPOSE]
    hz = ud[o_hz:o_hz + 4 * 3 * n].reshape((2, 2, 3, n))
    hidc = ud[o_hid:o_hid + MAX_WS * 2 * NOUT].reshape((MAX_WS, 2, NOUT))
    return data, pose, outc, tab, tpose, hz, hidc


@njit(cache=True, error_model="numpy", inline="always")
def _gap_views(ud):
    """The gap table's blocks ``gaps, scal, emap`` (placeholders with Hertz contact)."""
    n = int(ud[H_N])
    if int(ud[H_CONTACT]) > 0:
        ne = int(ud[H_NH_NE])
        mnh = int(ud[H_NH_M])
        o_nh = int(ud[H_OFF_NH])
        nhg = ud[o_nh:o_nh + ne * 4 * mnh].reshape((ne, 4, mnh))
        o2 = o_nh + ne * 4 * mnh
        nhs = ud[o2:o2 + ne * _nht.NSCAL].reshape((ne, _nht.NSCAL))
        o3 = o2 + ne * _nht.NSCAL
        emap = ud[o3:o3 + 8 * n].reshape((2, 2, 2, n))
    else:
        nhg = np.zeros((1, 4, 1))
        nhs = np.zeros((1, _nht.NSCAL))
        emap = -np.ones((2, 2, 2, 1))
    return nhg, nhs, emap


@njit(cache=True, error_model="numpy", inline="always")
def _wheelset_state(qpos, qvel, ud, w, R, st):
    """Fill ``st`` with wheelset ``w``'s state and ``R`` with its rotation; returns its free
    joint's and spin hinge's dof addresses (free joint: world linear velocity, body-frame
    angular velocity; spin -1: prescribed)."""
    base = WS_BASE + w * WS_LEN
    qa = int(ud[base])
    da = int(ud[base + 1])
    sd = int(ud[base + 2])
    quat2mat(qpos[qa + 3], qpos[qa + 4], qpos[qa + 5], qpos[qa + 6], R)
    # axle direction (body y) in world; roll about X and yaw about Z of the axle
    ax = R[0, 1]
    ay = R[1, 1]
    az = R[2, 1]
    psi = math.atan2(-ax, ay)
    st[W_CX] = qpos[qa]
    st[W_CY] = qpos[qa + 1]
    st[W_CZ] = qpos[qa + 2]
    saz = max(-1.0, min(1.0, az))
    st[W_ROLL] = math.asin(saz)
    st[W_SINROLL] = saz
    st[W_COSROLL] = math.sqrt(1.0 - saz * saz)
    st[W_PSI] = psi
    st[W_COSPSI] = math.cos(psi)
    st[W_SINPSI] = math.sin(psi)
    vcx = qvel[da] + ud[H_V]
    st[W_VX] = vcx
    st[W_VY] = qvel[da + 1]
    st[W_VZ] = qvel[da + 2]
    wl0 = qvel[da + 3]
    wl1 = qvel[da + 4]
    wl2 = qvel[da + 5]
    om = ud[base + 3] if sd < 0 else qvel[sd]
    st[W_WX] = R[0, 0] * wl0 + R[0, 1] * wl1 + R[0, 2] * wl2 + om * ax
    st[W_WY] = R[1, 0] * wl0 + R[1, 1] * wl1 + R[1, 2] * wl2 + om * ay
    st[W_WZ] = R[2, 0] * wl0 + R[2, 1] * wl1 + R[2, 2] * wl2 + om * az
    st[W_TANG] = 1.0 if (int(ud[H_METHOD]) != M_NONE and vcx > ud[H_VMIN]) else 0.0
    # bracketing nodes for the Hertz reference values (same rule as the table lookup)
    n = int(ud[H_N])
    tt = min(max((st[W_CY] - ud[H_Y0]) / ud[H_DY], 0.0), n - 1.0)
    i0 = min(int(math.floor(tt)), n - 2)
    st[W_T] = tt
    st[W_I0] = i0
    st[W_WGT] = tt - i0
    return da, sd


@njit(cache=True, error_model="numpy", inline="always")
def _apply_wrench(qfrc, da, sd, R, Fx, Fy, Fz, Mx, My, Mz):
    """Add a wrench (world axes, about the wheelset centre) to the free joint's dofs at ``da``
    (rotational dofs in the body frame: R^T M) and its axle component to the spin dof ``sd``."""
    qfrc[da] += Fx
    qfrc[da + 1] += Fy
    qfrc[da + 2] += Fz
    qfrc[da + 3] += R[0, 0] * Mx + R[1, 0] * My + R[2, 0] * Mz
    qfrc[da + 4] += R[0, 1] * Mx + R[1, 1] * My + R[2, 1] * Mz
    qfrc[da + 5] += R[0, 2] * Mx + R[1, 2] * My + R[2, 2] * Mz
    if sd >= 0:
        qfrc[sd] += R[0, 1] * Mx + R[1, 1] * My + R[2, 1] * Mz


@njit(cache=True, error_model="numpy")
def kernel(qpos, qvel, qfrc, ud, warm):
    """Add the wheel-rail forces of every wheelset to ``qfrc``; diagnostics into ``ud``'s out block.

    ``warm``: method "exact" may warm-start each contact from its workspace in ``ud`` (when
    :func:`sim.coupling.pack` enabled it) and updates it. The installed callback passes True;
    :func:`evaluate` (logging) False, so that logging never changes a run's sequence of solves.
    Returns the number of wheelsets outside their contact table (0 normally).
    """
    data, pose, outc, tab, tpose, hz, hidc = _views(ud)
    nhg, nhs, emap = _gap_views(ud)
    R = np.empty((3, 3))
    st = np.empty(NWSTATE)
    pt = np.empty(NPOINT)
    nout = 0
    for w in range(int(ud[H_NWS])):
        da, sd = _wheelset_state(qpos, qvel, ud, w, R, st)
        nout += lookup(ud[H_Y0], ud[H_DY], data, pose, st[W_CY], tab, tpose)
        Fx = 0.0
        Fy = 0.0
        Fz = 0.0
        Mx = 0.0
        My = 0.0
        Mz = 0.0
        for s in range(2):
            for k in range(2):
                o = outc[w, s, k]
                for f in range(NOUT):
                    o[f] = 0.0
                if tab[s, k, F_GAP] >= GAP_PRESENT:
                    continue
                _table_point(ud, s, k, data, pose, hz, tab, tpose, emap, nhs, st, pt)
                f6 = _contact(o, ud, w, s, k, (w * 2 + s) * 3 + k, warm, st, pt, nhg, nhs)
                Fx, Fy, Fz, Mx, My, Mz = _add6(Fx, Fy, Fz, Mx, My, Mz, f6)
            # a contact point hidden by the table's two slots (see _hidden_node)
            oh = hidc[w, s]
            for f in range(NOUT):
                oh[f] = 0.0
            kh = _hidden_point(ud, s, data, pose, hz, tab, emap, nhs, st, pt)
            if kh >= 0:
                f6 = _contact(oh, ud, w, s, kh, (w * 2 + s) * 3 + 2, warm, st, pt, nhg, nhs)
                Fx, Fy, Fz, Mx, My, Mz = _add6(Fx, Fy, Fz, Mx, My, Mz, f6)
        _apply_wrench(qfrc, da, sd, R, Fx, Fy, Fz, Mx, My, Mz)
    if nout > ud[H_STATUS]:
        ud[H_STATUS] = nout       # sticky: a wheelset has left its table since the last reset
    ud[H_NCALL] += 1.0
    return nout


# ---- the log's evaluation, kept for the next step's first stage ----------------------------
@njit(cache=True, inline="always")
def memo_store(qpos, qvel, act, na, qfrc, ud):
    """Keep the generalized forces ``qfrc`` (the callback's whole contribution: wheel-rail and
    suspension, summed from zero in the callback's order) of the state (qpos, qvel, act[:na]).

    The runner evaluates the kernels at every logged state for the outputs; the next RK4
    step's first stage evaluates the callback at that same state (MuJoCo's mj_step starts with
    mj_forward), which :func:`memo_take` then answers from here: the same numbers, bit for bit
    (:func:`sim.coupling.pack` keeps a memo only for a model whose MuJoCo passive forces are
    zero, e.g. not the flexible carbody's sprung hinge: adding the kept sum then equals adding
    its terms), one evaluation fewer per logged sample. Method "exact": the log solves warm
    from the callback's workspaces (:func:`sim.series._evaluate`), exactly the solve the first
    stage would make."""
    o = int(ud[H_OFF_MEMO])
    if o <= 0:
        return
    m = MEMO_DOF
    for i in range(qpos.shape[0]):
        ud[o + 1 + i] = qpos[i]
    for i in range(qvel.shape[0]):
        ud[o + 1 + m + i] = qvel[i]
        ud[o + 1 + 3 * m + i] = qfrc[i]
    for i in range(na):
        ud[o + 1 + 2 * m + i] = act[i]
    ud[o + 1 + 4 * m] = ud[H_V]
    ud[o] = 1.0


@njit(cache=True, inline="always")
def memo_take(qpos, qvel, act, na, qfrc, ud):
    """Add the kept forces to ``qfrc`` if (qpos, qvel, act[:na]) and the speed are exactly the
    kept ones (:func:`memo_store`); True if it did. Either way the memo is spent: a later call at another
    state must not find it."""
    o = int(ud[H_OFF_MEMO])
    if o <= 0 or ud[o] == 0.0:
        return False
    ud[o] = 0.0
    m = MEMO_DOF
    if ud[o + 1 + 4 * m] != ud[H_V]:
        return False
    for i in range(qpos.shape[0]):
        if ud[o + 1 + i] != qpos[i]:
            return False
    for i in range(qvel.shape[0]):
        if ud[o + 1 + m + i] != qvel[i]:
            return False
    for i in range(na):
        if ud[o + 1 + 2 * m + i] != act[i]:
            return False
    for i in range(qvel.shape[0]):
        qfrc[i] += ud[o + 1 + 3 * m + i]
    return True


def evaluate(data) -> tuple[np.ndarray, int]:
    """Run the kernel at ``data``'s state from Python (for logging); returns (qfrc, n_out)."""
    qfrc = np.zeros(data.qvel.shape[0])
    ud = data.userdata
    n_out = kernel(data.qpos, data.qvel, qfrc, ud, False) if ud[H_NWS] > 0 else 0
    if ud[H_OFF_SUSP] > 0:
        act = data.act if data.act.size else np.zeros(1)
        _susp.kernel(data.qpos, data.qvel, qfrc, act, ud, int(ud[H_OFF_SUSP]))
    return qfrc, n_out
