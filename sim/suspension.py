"""Suspension force elements: UIC hangers and leaf springs between axle boxes and carbody.

Each suspension point (a spring eye: 2 wheelsets x 2 sides x 2 eyes) joins a point of the
wheelset's non-rotating body (the axle box and the leaf spring on it) to a point of the carbody
that coincides with it at rest. Its displacement ``d`` (the box point relative to the carbody
point, carbody axes) and rate drive three elements:

* **vertical, the half leaf spring** at that eye: compression force
  ``Fv = W0 + kv dz + cv dz' + f(dz) + bump stops``, ``W0`` the static eye load, ``f`` a friction
  element whose breakout follows the spring's elastic load, ``Fd = mu_leaf (W0 + kv dz)``;
* **lateral and longitudinal, the hanger** carrying ``N = max(Fv, 0)``: ``F = N (k2 d + f(d))``
  plus the axle guard's bump stop, with the Jenkins constants per newton of
  :mod:`models.two_axle.hanger` (pendulum stiffness, rolling stick stiffness, breakout).

**Friction element** (Iwnicki, Stichel, Orlova, Hecht, VSD 53(7) 2015, sec. 3.1: a spring ``k1`` in
series with a Coulomb slider, in parallel with ``k2``). Its state is the stretch ``u`` of the
series spring, ``f = k1 clip(u, -u_b, u_b)`` with ``u_b = Fd / k1``:

* stick, ``|u| < u_b`` or ``u x' <= 0``: ``u' = x'``, so ``u - x`` is constant (no drift under
  any load below breakout);
* slip: ``u'`` keeps ``u`` on the limit, ``u' = sign(u) min(sign(u) x', u_b')``, which is 0 when
  the limit is fixed (the hangers: ``u_b`` is geometry) and follows a changing spring load.

The rounded variant is Dahl's model with exponent 1 (Dahl, The Aerospace Corporation report
TOR-0158(3107-18)-1, 1968), ``u' = x' - |x'| u / u_b``: its loop approaches the limit
exponentially over the length ``u_b``, the exponential form Fancher et al. (SAE 800905, 1980)
gave for leaf springs.

The states live in ``mjData.act`` (the components of one actuator of user dynamics and zero
gain), so MuJoCo's integrator integrates them with the positions: the passive callback writes
their rates into ``userdata`` and the act-dynamics callback copies them into ``act_dot``. Both
are functions of the current state only: RK4's four evaluations per step see consistent values
(no side effects).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._rotation import quat2mat

# ---- block layout (offsets within the suspension block of userdata) ------------------------
S_NPT, S_CQ, S_CD, S_BEND, S_RATE, S_OUT, S_BENDQ = range(7)
S_HEAD = 8
# per point
P_WQ, P_WD, P_REAR = 0, 1, 2           # wheelset qpos/dof address (-1: fixed), on the rear half
P_WX = 3                               # fixed wheelset: its world x (y = 0, z = r0, no rotation)
P_WZ = 4
P_PC = 5                               # attach point on the carbody (carbody frame), 3
P_PW = 8                               # attach point on the wheelset body (its frame), 3
P_KV, P_CV, P_W0, P_MUL, P_K1V, P_KINDV, P_COMP, P_EXT, P_KSV = range(11, 20)
P_H = 20                               # hanger: lateral block, longitudinal block (P_HLEN each)
H_K1, H_K2, H_FD, H_KIND, H_CLR, H_KS = range(6)
P_HLEN = 6
P_ACT = P_H + 2 * P_HLEN               # act index of (lateral, longitudinal, vertical) or -1
PREC = P_ACT + 3
# outputs per point: d (3), force on the box in carbody axes (3), N, d' (3)
OUT_FIELDS = ("dx", "dy", "dz", "fx", "fy", "fz", "N", "vx", "vy", "vz")
NOUTP = len(OUT_FIELDS)
MAX_POINTS = 8                         # spring eyes of a two-axle vehicle
#: room a model's block may take in userdata (points, one state per element, outputs)
MAX_BLOCK = S_HEAD + MAX_POINTS * (PREC + 3 + NOUTP)
JENKINS, DAHL = 0, 1
KINDS = {"jenkins": JENKINS, "dahl": DAHL}


@njit(cache=True, inline="always")
def element_force(k1, ub, u):
    """The friction branch's force ``k1 clip(u, -u_b, u_b)`` (0 without a limit)."""
    if ub <= 0.0 or k1 <= 0.0:
        return 0.0
    return k1 * min(max(u, -ub), ub)


@njit(cache=True, inline="always")
def element_rate(u, xd, ub, ubd, kind):
    """``u'`` of the friction branch (module docstring) for the displacement rate ``xd``."""
    if ub <= 0.0:
        return 0.0                     # no limit (no load): the branch carries nothing
    if kind == DAHL:
        return xd - abs(xd) * min(max(u / ub, -1.0), 1.0)
    if abs(u) < ub or u * xd <= 0.0:
        return xd
    s = 1.0 if u > 0.0 else -1.0
    return s * min(s * xd, ubd)


@njit(cache=True, inline="always")
def bump(x, lo, hi, k):
    """Bump-stop force (opposing) beyond ``[lo, hi]``: ``k (x - hi)`` above, ``k (x - lo)`` below."""
    if x > hi:
        return k * (x - hi)
    if x < lo:
        return k * (x - lo)
    return 0.0


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _apply(qfrc, qpos, da, qa, R, m0, m1, m2, f0, f1, f2):
    """``J^T F`` of a world force ``F`` at the world point ``M`` on a free body (its dofs ``da``)."""
    mx, my, mz = _cross(m0 - qpos[qa], m1 - qpos[qa + 1], m2 - qpos[qa + 2], f0, f1, f2)
    qfrc[da] += f0
    qfrc[da + 1] += f1
    qfrc[da + 2] += f2
    for i in range(3):
        qfrc[da + 3 + i] += R[0, i] * mx + R[1, i] * my + R[2, i] * mz


@njit(cache=True)
def hanger_force(h, N, x, xd, u):
    """Hanger force along one axis (N) and its state's rate: ``N (k2 x + k1 clip(u))`` + stop."""
    k1 = h[H_K1] * N
    ub = h[H_FD] / h[H_K1] if h[H_K1] > 0.0 else 0.0
    f = h[H_K2] * N * x + element_force(k1, ub, u)
    f += bump(x, -h[H_CLR], h[H_CLR], h[H_KS])
    return f, element_rate(u, xd, ub, 0.0, int(h[H_KIND]))


@njit(cache=True)
def spring_force(p, dz, dzd, u):
    """Half leaf spring's compression force (N) and its friction state's rate."""
    fel = p[P_W0] + p[P_KV] * dz
    k1 = p[P_K1V]
    ub = 0.0
    ubd = 0.0
    if k1 > 0.0 and fel > 0.0:
        ub = p[P_MUL] * fel / k1
        ubd = p[P_MUL] * p[P_KV] * dzd / k1
    f = fel + p[P_CV] * dzd + element_force(k1, ub, u)
    f += bump(dz, -p[P_EXT], p[P_COMP], p[P_KSV])
    return f, element_rate(u, dzd, ub, ubd, int(p[P_KINDV]))


@njit(cache=True)
def kernel(qpos, qvel, qfrc, act, ud, off):
    """Add every suspension point's forces to ``qfrc``; rates of the states into ``ud``.

    ``off``: start of the suspension block in ``ud``. Rates go to ``ud[rate + i]`` for the
    state ``act[i]`` (read back by the act-dynamics callback); per-point outputs
    (:data:`OUT_FIELDS`) to the block's output area. Relative displacement and rate in the
    carbody (half's) axes: ``d = Rh^T (Pw - Pc)``, ``d' = Rh^T (vw - vc) - wh x d``.
    """
    npt = int(ud[off + S_NPT])
    cq = int(ud[off + S_CQ])
    cd = int(ud[off + S_CD])
    bend = int(ud[off + S_BEND])
    rate = int(ud[off + S_RATE])
    outo = int(ud[off + S_OUT])
    Rc = np.empty((3, 3))
    Rh = np.empty((3, 3))
    Rw = np.eye(3)
    quat2mat(qpos[cq + 3], qpos[cq + 4], qpos[cq + 5], qpos[cq + 6], Rc)
    xc0, xc1, xc2 = qpos[cq], qpos[cq + 1], qpos[cq + 2]
    # carbody angular velocity (world) from its body-frame dofs
    wc0 = Rc[0, 0] * qvel[cd + 3] + Rc[0, 1] * qvel[cd + 4] + Rc[0, 2] * qvel[cd + 5]
    wc1 = Rc[1, 0] * qvel[cd + 3] + Rc[1, 1] * qvel[cd + 4] + Rc[1, 2] * qvel[cd + 5]
    wc2 = Rc[2, 0] * qvel[cd + 3] + Rc[2, 1] * qvel[cd + 4] + Rc[2, 2] * qvel[cd + 5]
    phi = qpos[int(ud[off + S_BENDQ])] if bend >= 0 else 0.0
    phid = qvel[bend] if bend >= 0 else 0.0
    cph = math.cos(phi)
    sph = math.sin(phi)
    wq_last = -2
    for i in range(npt):
        p = ud[off + S_HEAD + i * PREC:off + S_HEAD + (i + 1) * PREC]
        wq = int(p[P_WQ])
        wd = int(p[P_WD])
        rear = p[P_REAR] > 0.0 and bend >= 0
        # the carbody half's frame (the rear half turns by phi about the carbody's y axis)
        for r_ in range(3):
            if rear:
                Rh[r_, 0] = Rc[r_, 0] * cph - Rc[r_, 2] * sph
                Rh[r_, 2] = Rc[r_, 0] * sph + Rc[r_, 2] * cph
            else:
                Rh[r_, 0] = Rc[r_, 0]
                Rh[r_, 2] = Rc[r_, 2]
            Rh[r_, 1] = Rc[r_, 1]
        wh0, wh1, wh2 = wc0, wc1, wc2
        if rear:
            wh0 += phid * Rc[0, 1]
            wh1 += phid * Rc[1, 1]
            wh2 += phid * Rc[2, 1]
        pc0, pc1, pc2 = p[P_PC], p[P_PC + 1], p[P_PC + 2]
        r0 = Rh[0, 0] * pc0 + Rh[0, 1] * pc1 + Rh[0, 2] * pc2
        r1 = Rh[1, 0] * pc0 + Rh[1, 1] * pc1 + Rh[1, 2] * pc2
        r2 = Rh[2, 0] * pc0 + Rh[2, 1] * pc1 + Rh[2, 2] * pc2
        c0, c1, c2 = _cross(wh0, wh1, wh2, r0, r1, r2)
        Pc0, Pc1, Pc2 = xc0 + r0, xc1 + r1, xc2 + r2
        vc0, vc1, vc2 = qvel[cd] + c0, qvel[cd + 1] + c1, qvel[cd + 2] + c2
        pw0, pw1, pw2 = p[P_PW], p[P_PW + 1], p[P_PW + 2]
        if wq >= 0:
            if wq != wq_last:
                quat2mat(qpos[wq + 3], qpos[wq + 4], qpos[wq + 5], qpos[wq + 6], Rw)
                wq_last = wq
            s0 = Rw[0, 0] * pw0 + Rw[0, 1] * pw1 + Rw[0, 2] * pw2
            s1 = Rw[1, 0] * pw0 + Rw[1, 1] * pw1 + Rw[1, 2] * pw2
            s2 = Rw[2, 0] * pw0 + Rw[2, 1] * pw1 + Rw[2, 2] * pw2
            ww0 = Rw[0, 0] * qvel[wd + 3] + Rw[0, 1] * qvel[wd + 4] + Rw[0, 2] * qvel[wd + 5]
            ww1 = Rw[1, 0] * qvel[wd + 3] + Rw[1, 1] * qvel[wd + 4] + Rw[1, 2] * qvel[wd + 5]
            ww2 = Rw[2, 0] * qvel[wd + 3] + Rw[2, 1] * qvel[wd + 4] + Rw[2, 2] * qvel[wd + 5]
            e0, e1, e2 = _cross(ww0, ww1, ww2, s0, s1, s2)
            Pw0, Pw1, Pw2 = qpos[wq] + s0, qpos[wq + 1] + s1, qpos[wq + 2] + s2
            vw0, vw1, vw2 = qvel[wd] + e0, qvel[wd + 1] + e1, qvel[wd + 2] + e2
        else:
            Pw0, Pw1, Pw2 = p[P_WX] + pw0, pw1, p[P_WZ] + pw2
            vw0 = vw1 = vw2 = 0.0
        g0, g1, g2 = Pw0 - Pc0, Pw1 - Pc1, Pw2 - Pc2
        h0, h1, h2 = vw0 - vc0, vw1 - vc1, vw2 - vc2
        # into the half's axes
        d0 = Rh[0, 0] * g0 + Rh[1, 0] * g1 + Rh[2, 0] * g2
        d1 = Rh[0, 1] * g0 + Rh[1, 1] * g1 + Rh[2, 1] * g2
        d2 = Rh[0, 2] * g0 + Rh[1, 2] * g1 + Rh[2, 2] * g2
        l0 = Rh[0, 0] * wh0 + Rh[1, 0] * wh1 + Rh[2, 0] * wh2
        l1 = Rh[0, 1] * wh0 + Rh[1, 1] * wh1 + Rh[2, 1] * wh2
        l2 = Rh[0, 2] * wh0 + Rh[1, 2] * wh1 + Rh[2, 2] * wh2
        k0, k1, k2 = _cross(l0, l1, l2, d0, d1, d2)
        dd0 = Rh[0, 0] * h0 + Rh[1, 0] * h1 + Rh[2, 0] * h2 - k0
        dd1 = Rh[0, 1] * h0 + Rh[1, 1] * h1 + Rh[2, 1] * h2 - k1
        dd2 = Rh[0, 2] * h0 + Rh[1, 2] * h1 + Rh[2, 2] * h2 - k2
        a_lat = int(p[P_ACT])
        a_lon = int(p[P_ACT + 1])
        a_v = int(p[P_ACT + 2])
        fv, rv = spring_force(p, d2, dd2, act[a_v] if a_v >= 0 else 0.0)
        N = max(fv, 0.0)
        fy, ry = hanger_force(p[P_H:P_H + P_HLEN], N, d1, dd1, act[a_lat] if a_lat >= 0 else 0.0)
        fx, rx = hanger_force(p[P_H + P_HLEN:P_H + 2 * P_HLEN], N, d0, dd0,
                              act[a_lon] if a_lon >= 0 else 0.0)
        if a_v >= 0:
            ud[rate + a_v] = rv
        if a_lat >= 0:
            ud[rate + a_lat] = ry
        if a_lon >= 0:
            ud[rate + a_lon] = rx
        o = outo + i * NOUTP
        ud[o] = d0
        ud[o + 1] = d1
        ud[o + 2] = d2
        ud[o + 3] = -fx
        ud[o + 4] = -fy
        ud[o + 5] = -fv
        ud[o + 6] = N
        ud[o + 7] = dd0
        ud[o + 8] = dd1
        ud[o + 9] = dd2
        # force on the box (world), its opposite on the carbody, both at the points' midpoint
        F0 = -(Rh[0, 0] * fx + Rh[0, 1] * fy + Rh[0, 2] * fv)
        F1 = -(Rh[1, 0] * fx + Rh[1, 1] * fy + Rh[1, 2] * fv)
        F2 = -(Rh[2, 0] * fx + Rh[2, 1] * fy + Rh[2, 2] * fv)
        M0, M1, M2 = 0.5 * (Pw0 + Pc0), 0.5 * (Pw1 + Pc1), 0.5 * (Pw2 + Pc2)
        if wq >= 0:
            _apply(qfrc, qpos, wd, wq, Rw, M0, M1, M2, F0, F1, F2)
        _apply(qfrc, qpos, cd, cq, Rc, M0, M1, M2, -F0, -F1, -F2)
        if rear:
            t0, t1, t2 = _cross(M0 - xc0, M1 - xc1, M2 - xc2, -F0, -F1, -F2)
            qfrc[bend] += Rc[0, 1] * t0 + Rc[1, 1] * t1 + Rc[2, 1] * t2


# ---- Python side ---------------------------------------------------------------------------
def block_size(info, na: int) -> int:
    """Doubles of the suspension block for a built model (0 without suspension points)."""
    n = len(info.points)
    return 0 if n == 0 else S_HEAD + n * PREC + na + n * NOUTP


def block(model, info, off: int) -> np.ndarray:
    """The suspension block for ``model`` (built as ``info`` says), to sit at ``ud[off:]``."""
    import mujoco
    n = len(info.points)
    if n > MAX_POINTS or model.na > 3 * n:
        raise ValueError(f"{n} suspension points with {model.na} states exceed the block's room "
                         f"({MAX_POINTS} points, 3 states each)")
    if model.na and not (model.nu == 1 and model.actuator_actadr[0] == 0
                         and model.actuator_actnum[0] == model.na):
        raise ValueError(f"the {model.na} friction states must be the act of one actuator "
                         f"(nu = {model.nu}, actuator_actnum = {model.actuator_actnum.tolist()})")
    b = np.zeros(block_size(info, model.na))
    if n == 0:
        return b
    cj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "carbody")
    bj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "carbody_bending")
    b[S_NPT] = n
    b[S_CQ] = model.jnt_qposadr[cj]
    b[S_CD] = model.jnt_dofadr[cj]
    b[S_BEND] = model.jnt_dofadr[bj] if bj >= 0 else -1
    b[S_BENDQ] = model.jnt_qposadr[bj] if bj >= 0 else -1
    b[S_RATE] = off + S_HEAD + n * PREC
    b[S_OUT] = off + S_HEAD + n * PREC + model.na
    for i, pt in enumerate(info.points):
        r = b[S_HEAD + i * PREC:S_HEAD + (i + 1) * PREC]
        wj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, info.wheelsets[pt["wheelset"]])
        r[P_WQ] = model.jnt_qposadr[wj] if wj >= 0 else -1
        r[P_WD] = model.jnt_dofadr[wj] if wj >= 0 else -1
        r[P_REAR] = 1.0 if pt["rear"] else 0.0
        r[P_WX] = pt["wheelset_x"]
        r[P_WZ] = pt["wheelset_z"]
        r[P_PC:P_PC + 3] = pt["pc"]
        r[P_PW:P_PW + 3] = pt["pw"]
        r[P_KV], r[P_CV], r[P_W0], r[P_MUL], r[P_K1V] = (pt["kv"], pt["cv"], pt["w0"],
                                                         pt["mu_leaf"], pt["k1v"])
        r[P_KINDV], r[P_COMP], r[P_EXT], r[P_KSV] = pt["kindv"], pt["comp"], pt["ext"], pt["ksv"]
        r[P_H:P_H + P_HLEN] = pt["lat"]
        r[P_H + P_HLEN:P_H + 2 * P_HLEN] = pt["lon"]
        r[P_ACT:P_ACT + 3] = pt["acts"]
    return b


def outputs(ud: np.ndarray, off: int) -> np.ndarray:
    """View ``out[point, field]`` (:data:`OUT_FIELDS`) of the block at ``ud[off:]``."""
    n = int(ud[off + S_NPT])
    o = int(ud[off + S_OUT])
    return ud[o:o + n * NOUTP].reshape((n, NOUTP))
