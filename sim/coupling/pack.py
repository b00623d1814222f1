"""The userdata vector of one model and scene (:mod:`sim.coupling.layout`)."""
from __future__ import annotations

import math

import mujoco
import numpy as np

from .. import suspension as _susp
from .kernel import hidden_candidates, node_cos_sin
from .layout import (DATA_BASE, H_CHI, H_CONTACT, H_DY, H_ESTAR, H_FLEX, H_FNREF, H_G, H_HWIN, H_MARCH,
                     H_OFF_HNX, MARCHES,
                     H_LEN, H_MAGIC, H_METHOD, H_MU, H_MX, H_MY, H_N, H_NA, H_NH_M, H_NH_NE,
                     H_NQ, H_NU, H_NV, H_NWS, H_OFF_DATA, H_OFF_HID, H_OFF_HZ, H_OFF_NH,
                     H_OFF_OUT, H_OFF_POSE, H_OFF_SCR, H_OFF_SUSP, H_OFF_XTAB, H_OFF_XWS, H_R0, H_V,
                     H_VMIN, H_XFTOL, H_XWARM, H_Y0, HEADER, check_exact_ftol, MAGIC, MAX_WS, METHODS,
                     NOUT, NSCR, WS_BASE,
                     WS_LEN, XWS_SLOTS, userdata_size, xtab_block, xws_len, H_OFF_MEMO, MEMO_DOF,
                     MEMO_LEN, H_OFF_LANES, LANE_ROWS)
from wheelrail.kernels import F_A, F_B, F_GAP, GAP_PRESENT, hertz_ab
from wheelrail.nonhertz import table as _nht
def _own_passive(model) -> bool:
    """Whether MuJoCo adds passive forces of its own before the callback's (joint stiffness or
    damping, e.g. the flexible carbody's bending hinge; tendons, gravity compensation, a fluid):
    then the memo's kept sum would add in another order than the callback's terms
    (:func:`sim.coupling.kernel.memo_store`), so the model gets none."""
    return bool(np.any(model.jnt_stiffness) or np.any(model.dof_damping) or model.ntendon > 0
                or np.any(model.body_gravcomp) or model.opt.density > 0.0 or model.opt.viscosity > 0.0)


def pack(model, info, table, *, speed: float, method: str, mu: float, grid=(20, 20),
         flex: str = "three", march: str = "projection", fn_ref: float | None = None,
         chi: float | None = None,
         E: float | None = None, nu: float | None = None, v_min: float = 0.05,
         hidden_window: float = 2e-3, gap_table=None, exact_warm: bool = True,
         exact_ftol: float = 0.0) -> np.ndarray:
    """The userdata vector for one model/scene (see the layout constants).

    ``gap_table`` (:class:`wheelrail.nonhertz.table.GapTable` built on ``table``): the normal
    and tangential forces then come from its method (``"stripes"``, ``"equivalent-elastic"``)
    instead of Hertz and ``method``, which must be ``"fastsim"`` (the methods' tangential part
    is FASTSIM strip by strip) or ``"none"``; without it, Hertz.

    ``hidden_window`` (m): lateral range searched for a contact point the table's two slots
    hide at the current y (:func:`sim.coupling.kernel._hidden_node`); 0 switches the search
    off. 2 mm: it must cover the range over which a hidden point can still overlap at the wheel
    load (about 1.2 mm past the S1002/60E1 centre jump, see that function). A wider range adds
    no phantom overlap: at the rigid pose no hidden point overlaps anywhere in the 0.18 / 0.4
    study tables (|y| <= 8 mm, 5 um steps) with ranges of 0.5-3 mm.

    ``exact_warm`` (method "exact"): each contact's solve starts from that contact's last
    solution (pressure, tractions, Anderson pairs; :func:`wheelrail.kernels.exact_totals_ws`),
    kept in this userdata (:data:`XWS_SLOTS` workspaces of :func:`xws_len` doubles). The forces
    are the discrete exact-theory solution to the solver's tolerance either way (a warm and a
    cold solve differ by ~1e-7 mu fn), 2-3x faster warm, but they then depend on the sequence of
    callback calls within that tolerance: a run is reproducible from ``pack``/reset (the state
    is part of this ``mjData``: each MjData handed to ``mujoco.rollout`` has its own, but
    userdata is not part of MuJoCo's physics state, so a rollout does not reset it -- re-pack
    the userdata between rollouts for bit-identical repeats), not bit-identical to a cold-start
    run. False: every call solves from zero (stateless).

    ``exact_ftol`` (method "exact", warm solves; in [0, 1e-3]): TANG stops also when an
    iteration's step changes the force by <= exact_ftol mu fn (``ftol`` of
    :func:`wheelrail.kernels.exact_totals_ws`), a bounded force error for fewer iterations;
    0 keeps the solver's max-step test alone. A scene's runs pass
    :attr:`sim.scenario.Scenario.exact_ftol_used` (1e-4 where the scene does not set it).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    if not (0.0 <= mu <= 2.0):
        raise ValueError(f"mu must be in [0, 2], got {mu!r}")
    if speed < 0.0 or not math.isfinite(speed):
        raise ValueError(f"speed must be >= 0 m/s, got {speed!r}")
    exact_ftol = check_exact_ftol(exact_ftol)
    mx, my = (int(grid[0]), int(grid[1]))
    if mx < 1 or my < 1:
        raise ValueError(f"grid must be two positive integers, got {grid!r}")
    p = info.params["contact"]
    E = p["E"] if E is None else E
    nu = p["nu"] if nu is None else nu
    n = table.n
    if gap_table is not None:
        if not isinstance(gap_table, _nht.GapTable):
            raise ValueError(f"gap_table must be a wheelrail.nonhertz.table.GapTable, got "
                             f"{type(gap_table).__name__}")
        if gap_table.emap.shape[3] != n:
            raise ValueError(f"gap_table has {gap_table.emap.shape[3]} nodes, the contact table {n}")
        if abs(gap_table.E - E) > 1e-9 * E or abs(gap_table.nu - nu) > 1e-12:
            raise ValueError(f"gap_table was built for E = {gap_table.E!r} Pa, nu = {gap_table.nu!r}; "
                             f"the contact has E = {E!r} Pa, nu = {nu!r}")
        if method not in ("fastsim", "none"):
            raise ValueError(f"contact {gap_table.method!r} takes method 'fastsim' (its FASTSIM "
                             f"strips) or 'none', got {method!r}")
    size = userdata_size(n, gap_table, method=method, grid=(mx, my), nu=nu)
    if model.nuserdata < size:
        raise ValueError(f"model.nuserdata = {model.nuserdata} < {size} needed; build with nuserdata")
    ud = np.zeros(model.nuserdata)
    ud[H_MAGIC] = MAGIC
    ud[H_NWS] = info.n_wheelsets
    ud[H_METHOD] = METHODS[method]
    ud[H_V] = speed
    ud[H_MU] = mu
    ud[H_G] = E / (2 * (1 + nu))
    ud[H_NU] = nu
    ud[H_MX] = mx
    ud[H_MY] = my
    ud[H_CHI] = p["hunt_crossley"] if chi is None else chi
    ud[H_FNREF] = p["fn_ref"] if fn_ref is None else fn_ref
    ud[H_N] = n
    ud[H_Y0] = table.y0
    ud[H_DY] = table.dy
    ud[H_R0] = table.r0
    ud[H_FLEX] = {"three": 0, "single": 1}[flex]
    if march not in MARCHES:
        raise ValueError(f"march must be one of {sorted(MARCHES)} (FASTSIM's slip march), got {march!r}")
    ud[H_MARCH] = MARCHES[march]
    ud[H_ESTAR] = E / (2 * (1 - nu ** 2))
    ud[H_VMIN] = v_min
    ud[H_LEN] = model.nuserdata
    ud[H_NQ] = model.nq
    ud[H_NV] = model.nv
    r0 = table.r0
    for w, name in enumerate(info.wheelsets):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ValueError(f"wheelset {name} has no free joint (wheelsets='fixed' has no contact forces)")
        base = WS_BASE + w * WS_LEN
        ud[base] = model.jnt_qposadr[jid]
        ud[base + 1] = model.jnt_dofadr[jid]
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"spin{w}")
        ud[base + 2] = model.jnt_dofadr[sid] if sid >= 0 else -1
        ud[base + 3] = speed / r0
    off = DATA_BASE
    ud[H_OFF_DATA] = off
    ud[off:off + table.data.size] = table.data.ravel()
    off += table.data.size
    ud[H_OFF_POSE] = off
    ud[off:off + table.pose.size] = table.pose.ravel()
    off += table.pose.size
    ud[H_OFF_HZ] = off
    ud[off:off + 12 * n] = hertz_reference(table, ud[H_FNREF], ud[H_ESTAR]).ravel()
    off += 12 * n
    ud[H_OFF_OUT] = off
    off += MAX_WS * 4 * NOUT
    ud[H_OFF_HID] = off
    off += MAX_WS * 2 * NOUT
    ud[H_HWIN] = int(math.ceil(hidden_window / table.dy)) if hidden_window > 0 else 0
    ud[H_OFF_HNX] = off
    ud[off:off + 8 * n] = hidden_candidates(table.data, int(ud[H_HWIN])).ravel()
    off += 8 * n
    ud[off:off + 8 * n] = node_cos_sin(table.data).ravel()      # kernel._node_cs
    off += 8 * n
    ud[H_OFF_SCR] = off
    off += NSCR
    ud[H_OFF_LANES] = off
    off += LANE_ROWS * my
    if max(model.nq, model.nv, model.na) <= MEMO_DOF and not _own_passive(model):
        ud[H_OFF_MEMO] = off            # flag 0: no evaluation kept yet
    off += MEMO_LEN
    if gap_table is not None:
        ud[H_CONTACT] = gap_table.method_id
        ud[H_OFF_NH] = off
        ud[H_NH_NE] = gap_table.ne
        ud[H_NH_M] = gap_table.m
        ud[off:off + gap_table.size] = gap_table.flat()
        off += gap_table.size
    if method == "exact":
        ud[H_OFF_XWS] = off
        ud[H_XWARM] = 1.0 if exact_warm else 0.0
        ud[H_XFTOL] = exact_ftol
        off += XWS_SLOTS * xws_len(mx, my)     # zeros: no history (a cold first solve)
    if method == "exact-table":
        blk = xtab_block(nu)
        ud[H_OFF_XTAB] = off
        ud[off:off + blk.size] = blk
        off += blk.size
    _pack_suspension(ud, model, info, off)
    return ud


def _pack_suspension(ud, model, info, off: int) -> None:
    """Put the suspension elements' block (sim.suspension) at ``ud[off:]``, if the model has any."""
    blk = _susp.block(model, info, off)
    if blk.size == 0:
        return
    if off + blk.size > ud.size:
        raise ValueError(f"model.nuserdata = {ud.size} < {off + blk.size} needed; build with nuserdata")
    ud[H_OFF_SUSP] = off
    ud[H_NA] = model.na
    ud[off:off + blk.size] = blk


def pack_suspension_only(model, info) -> np.ndarray:
    """A userdata vector with the suspension elements and no wheel-rail contact (the wheelsets
    fixed or carried otherwise): suspension statics, the element loop."""
    ud = np.zeros(model.nuserdata)
    ud[H_MAGIC] = MAGIC
    ud[H_LEN] = model.nuserdata
    ud[H_NQ] = model.nq
    ud[H_NV] = model.nv
    _pack_suspension(ud, model, info, HEADER)
    return ud


def hertz_reference(table, fn_ref: float, estar: float) -> np.ndarray:
    """Hertz (a, b, delta) at ``fn_ref`` for every table node, ``hz[s, k, 3, n]``.

    Hertz's relations are exact power laws in the load (delta ~ fn^(2/3), a, b ~ fn^(1/3)), so
    these reference values give the contact at any load; absent points get zeros.
    """
    n = table.n
    hz = np.zeros((2, 2, 3, n))
    for s_ in range(2):
        for k in range(2):
            A = table.data[s_, k, F_A]
            B = table.data[s_, k, F_B]
            present = table.data[s_, k, F_GAP] < GAP_PRESENT
            for i in np.nonzero(present & (A > 0) & (B > 0))[0]:
                a, b, _, dl = hertz_ab(float(A[i]), float(B[i]), fn_ref, estar)
                hz[s_, k, :, i] = (a, b, dl)
    return hz

