"""A run's time series: the arrays of one run (docs/run_folder.md) and the one nopython call
that logs a sample into them.

Logging a sample re-evaluates the wheel-rail and suspension kernels at the current state (the
contact outputs the kernels leave in userdata are those of the integrator's last stage, not of
the step's end state), copies what the series hold and runs the per-sample health checks (a
non-finite state, a velocity beyond bounds, a normal-force explosion, a wheelset off both
rails). All of it is one compiled call: logging at 200 samples per simulated second and the checks
cost 8-16 % of a run's wall time at RK4 1 ms (BENCHMARKS.md, the study scenes' section).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim import coupling
from sim.coupling.kernel import memo_store
from sim import suspension as _susp

CONTACT_FIELDS = ("a", "b", "fn", "xi", "eta", "phi", "fx", "fy", "mz", "gamma", "r", "yr", "delta")
HIDDEN_FIELDS = CONTACT_FIELDS     # the hidden third point logs what the slots log (viz.rerun_log)
#: columns of the scalar block: time, speed, wheelset y (2), wheelset yaw (2), carbody y, yaw
SCALARS = ("t", "V", "wheelset_y0", "wheelset_y1", "wheelset_yaw0", "wheelset_yaw1",
           "carbody_y", "carbody_yaw")
#: bits of the health word :func:`log_sample` returns
NONFINITE, TOO_FAST, FN_EXPLOSION, LIFTED = 1, 2, 4, 8

_FIDX = np.array([coupling.OUT_FIELDS.index(f) for f in CONTACT_FIELDS], dtype=np.int64)


class Series:
    """The preallocated arrays of ``nlog`` samples and their named views (:meth:`as_dict`)."""

    def __init__(self, nlog: int, nb: int, record: bool):
        nf = len(CONTACT_FIELDS)
        self.scalars = np.full((nlog, len(SCALARS)), np.nan)
        self.contact = np.full((nlog, 2, 2, 2, nf), np.nan)
        self.mu = np.full((nlog, 2, 2, 2), np.nan)
        self.contact_pos = np.full((nlog, 2, 2, 2, 3), np.nan)   # contact point, track frame (m)
        # a third point per wheel that the table's two slots hide (sim.coupling._hidden_node)
        self.hidden = np.full((nlog, 2, 2, nf), np.nan)
        self.record = record
        rows = nlog if record else 0
        self.body_pos = np.full((rows, nb, 3), np.nan, dtype=np.float32)
        self.body_quat = np.full((rows, nb, 4), np.nan, dtype=np.float32)

    def as_dict(self, n: int) -> dict:
        """The first ``n`` samples under the run folder's names (docs/run_folder.md)."""
        s = self.scalars[:n]
        ser = {"t": s[:, 0].copy(), "V": s[:, 1].copy(), "wheelset_y": s[:, 2:4].copy(),
               "wheelset_yaw": s[:, 4:6].copy(), "carbody_y": s[:, 6].copy(),
               "carbody_yaw": s[:, 7].copy()}
        for j, f in enumerate(CONTACT_FIELDS):
            ser[f] = self.contact[:n, ..., j].copy()
        ser["mu"] = self.mu[:n].copy()
        ser["contact_pos"] = self.contact_pos[:n].copy()
        for j, f in enumerate(HIDDEN_FIELDS):
            ser[f + "_hidden"] = self.hidden[:n, ..., j].copy()
        if self.record:
            ser["body_pos"] = self.body_pos[:n].copy()
            ser["body_quat"] = self.body_quat[:n].copy()
        return ser


@njit(cache=True, inline="always")
def _yaw(q0, q1, q2, q3):
    """Yaw (rad) of the unit quaternion (w, x, y, z) about the vertical axis."""
    return math.atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))


@njit(cache=True)
def _evaluate(qpos, qvel, act, ud):
    """The wheel-rail kernel (and the suspension elements') at this state, kept for the next
    step's first stage (:func:`sim.coupling.kernel.memo_store`); returns the number of
    wheelsets outside their contact table (as :func:`sim.coupling.evaluate`).

    Where the memo serves the next step (``H_OFF_MEMO``), method "exact" solves here as that
    first stage would, warm from the callback's workspaces, and the stage takes the result: the
    run's sequence of solves is the one of plain stepping. Without a memo it solves cold and
    leaves the workspaces alone."""
    qfrc = np.zeros(qvel.shape[0])
    warm = ud[coupling.H_OFF_MEMO] > 0.0
    n_out = coupling.kernel(qpos, qvel, qfrc, ud, warm) if ud[coupling.H_NWS] > 0 else 0
    off = int(ud[coupling.H_OFF_SUSP])
    if off > 0:
        _susp.kernel(qpos, qvel, qfrc, act, ud, off)
    # the next step's first stage is this same state: it takes these forces (memo_take)
    memo_store(qpos, qvel, act, int(ud[coupling.H_NA]), qfrc, ud)
    return n_out


@njit(cache=True)
def log_sample(i, t, Vt, qpos, qvel, act, xpos, xquat, ud, ws_qadr, car_qadr, vx_adr, mu, vmax,
               fn_max, scalars, contact, mus, cpos, hidden, body_pos, body_quat, lifted):
    """Evaluate the kernels at the current state and log sample ``i`` (time ``t`` since the
    start, ``Vt`` = V times MuJoCo's time: the moving frame's travel). ``lifted[w]`` is set to
    whether neither wheel of wheelset ``w`` carries a normal load. Returns ``(n_out, health)``:
    the wheelsets outside their table and the bits :data:`NONFINITE` (a non-finite qpos or
    qvel), :data:`TOO_FAST` (a velocity above ``vmax``), :data:`FN_EXPLOSION` (a normal force
    above ``fn_max``), :data:`LIFTED` (a wheelset off both rails)."""
    n_out = _evaluate(qpos, qvel, act, ud)
    nws = ws_qadr.size
    V = ud[coupling.H_V]
    o = int(ud[coupling.H_OFF_OUT])
    oh = int(ud[coupling.H_OFF_HID])
    nout = coupling.NOUT
    scalars[i, 0] = t
    scalars[i, 1] = V + qvel[vx_adr]
    for w in range(nws):
        qa = ws_qadr[w]
        scalars[i, 2 + w] = qpos[qa + 1]
        scalars[i, 4 + w] = _yaw(qpos[qa + 3], qpos[qa + 4], qpos[qa + 5], qpos[qa + 6])
    if car_qadr >= 0:
        scalars[i, 6] = qpos[car_qadr + 1]
        scalars[i, 7] = _yaw(qpos[car_qadr + 3], qpos[car_qadr + 4], qpos[car_qadr + 5],
                             qpos[car_qadr + 6])
    fn_peak = 0.0
    for w in range(nws):
        off_both = True
        for s in range(2):
            fn_s = 0.0               # the wheel's load: its slots (NaN: none) and hidden point
            for k in range(2):
                base = o + ((w * 2 + s) * 2 + k) * nout
                for j in range(_FIDX.size):
                    contact[i, w, s, k, j] = ud[base + _FIDX[j]]
                mus[i, w, s, k] = mu
                absent = ud[base + coupling.O_R] <= 0.0
                for c in range(3):
                    cpos[i, w, s, k, c] = np.nan if absent else ud[base + coupling.O_PX + c]
                if not absent:
                    cpos[i, w, s, k, 0] += Vt
                fn = ud[base + coupling.O_FN]
                if not math.isnan(fn):
                    fn_s += fn
                    fn_peak = max(fn_peak, fn)
            hb = oh + (w * 2 + s) * nout
            for j in range(_FIDX.size):
                hidden[i, w, s, j] = ud[hb + _FIDX[j]]
            fh = ud[hb + coupling.O_FN]
            fn_s += fh
            if not math.isnan(fh):
                fn_peak = max(fn_peak, fh)
            off_both = off_both and fn_s <= 0.0
        lifted[w] = off_both
    if body_pos.shape[0] > 0:
        for b in range(body_pos.shape[1]):
            for c in range(3):
                body_pos[i, b, c] = xpos[b + 1, c]
            body_pos[i, b, 0] = xpos[b + 1, 0] + Vt
            for c in range(4):
                body_quat[i, b, c] = xquat[b + 1, c]
    health = 0
    for w in range(nws):
        if lifted[w]:
            health |= LIFTED
    finite = True
    for v in qpos:
        finite = finite and math.isfinite(v)
    vpeak = 0.0
    for v in qvel:
        finite = finite and math.isfinite(v)
        vpeak = max(vpeak, abs(v))
    if not finite:
        health |= NONFINITE
    if vpeak > vmax:
        health |= TOO_FAST
    if fn_peak > fn_max:
        health |= FN_EXPLOSION
    return n_out, health


def dummy_log_args() -> tuple:
    """Arguments of :func:`log_sample` after ``(i, t, Vt)`` for a one-sample log of nothing (a
    header without wheelsets): what the warm-ups compile with."""
    ud = np.zeros(coupling.HEADER + 8 * coupling.NOUT * coupling.MAX_WS)
    buf = Series(1, 1, False)
    return (np.zeros(7), np.zeros(6), np.zeros(1), np.zeros((2, 3)), np.zeros((2, 4)), ud,
            np.zeros(0, dtype=np.int64), -1, 0, 0.0, 1.0, 1.0, buf.scalars, buf.contact, buf.mu,
            buf.contact_pos, buf.hidden, buf.body_pos, buf.body_quat, np.zeros(0, dtype=np.bool_))


def warm_up() -> None:
    """Compile (or load from numba's cache) :func:`log_sample` outside a run's timing."""
    log_sample(0, 0.0, 0.0, *dummy_log_args())
