"""The scene linearised about its centred run: MuJoCo's discrete transition matrix, with the
friction states' columns from whole steps (:func:`linearise`; used by :mod:`sim.stability` and
:func:`sim.numerics.fastest_modes`)."""
from __future__ import annotations

import mujoco
import numpy as np

from . import coupling, runner
from .scenario import Scenario


def linearise(scn: Scenario, v_kmh: float, *, settle_s: float = 0.6, eps: float = 1e-6):
    """``(A, dt, sim)``: MuJoCo's discrete transition matrix (``mjd_transitionFD``, centred
    differences of size ``eps``) of the scene at ``v_kmh`` about its centred steady run (released
    without offset, settled for ``settle_s``), its time step and the prepared simulation. The
    continuous eigenvalues are ``log(eig(A)) / dt`` (:func:`sim.stability.eigen`)."""
    sc = scn.replace(speed_kmh=v_kmh, y0_m=0.0, yaw0_rad=0.0).validate()
    sim = runner.prepare(sc)
    m, d = sim.model, sim.data
    dt = m.opt.timestep
    nx = 2 * m.nv + m.na
    A = np.zeros((nx, nx))
    with coupling.installed():
        mujoco.mj_step(m, d, nstep=max(1, int(settle_s / dt)))
        mujoco.mjd_transitionFD(m, d, eps, True, A, None, None, None)
        _act_columns(m, d, eps, A)
    return A, dt, sim


def _act_columns(m, d, eps: float, A: np.ndarray) -> None:
    """Overwrite the columns of ``A`` for the activation states (the friction elements') with
    centred differences of whole steps. ``mjd_transitionFD`` perturbs ``act`` and recomputes the
    step from the actuation stage on, skipping the velocity stage where the passive callback
    runs; the friction elements' forces and rates there are functions of ``act``, so its columns
    would leave them out (zero force change)."""
    nv, na = m.nv, m.na
    if na == 0:
        return
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, s0, spec)
    ud0 = d.userdata.copy()

    def step(j, sign):
        mujoco.mj_setState(m, d, s0, spec)
        d.userdata[:] = ud0
        d.act[j] += sign * eps
        mujoco.mj_step(m, d)
        return d.qpos.copy(), d.qvel.copy(), d.act.copy()

    dq = np.zeros(nv)
    for j in range(na):
        qp, vp, ap = step(j, +1.0)
        qm, vm, am = step(j, -1.0)
        mujoco.mj_differentiatePos(m, dq, 2.0 * eps, qm, qp)
        A[:nv, 2 * nv + j] = dq
        A[nv:2 * nv, 2 * nv + j] = (vp - vm) / (2.0 * eps)
        A[2 * nv:, 2 * nv + j] = (ap - am) / (2.0 * eps)
    mujoco.mj_setState(m, d, s0, spec)
    d.userdata[:] = ud0
