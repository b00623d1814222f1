"""Per-call cost of the creep-force totals kernels the force callback calls (the time-stepping
path): the linear theory, FASTSIM's variants, Polach, FaStrip (exact-table: bench_exact_table).

Each kernel is called from a numba loop over 2000 slightly different contacts (so no Python
dispatch is timed); the figure is the median over 15 rounds of the time per call, the kernels
timed in turn within each round (:func:`_interleaved_us`).
"""
from __future__ import annotations

import time

import numpy as np
from numba import njit

from wheelrail.creep import E_STEEL
from wheelrail.creep import NU_STEEL as NU
from wheelrail.kernels import (FASTSIM_MODIFIED_CODES, LANE_ROWS, fastrip_totals,
                               fastsim_totals_march, fastsim_totals_ws, linear_totals,
                               polach_totals)

G = E_STEEL / (2 * (1 + NU))


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_fastsim(a, b, fn, xi, eta, phi, mx, my, bound, flex, lanes=True):
    """As the callback calls it: one workspace for all calls (``lanes=False``: a workspace too
    narrow for the strips side by side, so they are marched one by one)."""
    w = np.empty((LANE_ROWS, my if lanes else 0))
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = fastsim_totals_ws(a[k], b[k], fn[k], xi[k], eta[k], phi[k], 0.3, G, NU,
                                       mx, my, bound, flex, w)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_march(a, b, fn, xi, eta, phi, mx, my, bound, flex, march):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = fastsim_totals_march(a[k], b[k], fn[k], xi[k], eta[k], phi[k], 0.3, G, NU,
                                          mx, my, bound, flex, march)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_fastrip(a, b, fn, xi, eta, phi, mx, my):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = fastrip_totals(a[k], b[k], fn[k], xi[k], eta[k], phi[k], 0.3, G, NU, mx, my)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_polach(a, b, fn, xi, eta, phi):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = polach_totals(a[k], b[k], fn[k], xi[k], eta[k], phi[k], 0.3, G, NU)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_linear(a, b, xi, eta, phi):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = linear_totals(a[k], b[k], xi[k], eta[k], phi[k], G, NU)
        s += fx + fy + mz
    return s


def _cases(n=2000, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(4e-3, 7e-3, n)
    b = rng.uniform(3e-3, 6e-3, n)
    fn = rng.uniform(3e4, 8e4, n)
    xi = rng.normal(0, 1e-3, n)
    eta = rng.normal(0, 2e-3, n)
    phi = rng.normal(0, 0.3, n)
    return a, b, fn, xi, eta, phi


def _interleaved_us(jobs, n, reps=15):
    """Median time per contact (us) of each (fun, args) job, the jobs timed in turn within each
    of ``reps`` rounds so that a change of the machine's load moves them alike."""
    for fun, args in jobs:
        fun(*args)  # JIT warm-up, not timed
    ts = [[] for _ in jobs]
    for _ in range(reps):
        for k, (fun, args) in enumerate(jobs):
            t0 = time.perf_counter()
            fun(*args)
            ts[k].append(time.perf_counter() - t0)
    return [float(np.median(t)) / n * 1e6 for t in ts]


def run() -> str:
    a, b, fn, xi, eta, phi = _cases()
    n = a.size
    c6, args = (a, b, fn, xi, eta, phi), (a, b, fn, xi, eta, phi, 20, 20)
    jobs = [("linear (Kalker, eq. 5)", "-", _loop_linear, (a, b, xi, eta, phi))]
    for bound, bname in ((0, "fastsim (parabolic)"), (1, "fastsim-elliptic")):
        for m in (10, 20, 40):
            jobs.append((bname, f"{m}×{m}", _loop_fastsim, c6 + (m, m, bound, 0)))
    for bound, bname in ((0, "fastsim (parabolic), strips one by one"),
                         (1, "fastsim-elliptic, strips one by one")):
        for m in (20, 40):
            jobs.append((bname, f"{m}×{m}", _loop_fastsim, c6 + (m, m, bound, 0, False)))
    jobs.append(("fastsim, single flexibility", "20×20", _loop_fastsim, args + (0, 1)))
    for bound, bname in ((0, "fastsim, second-order march"),
                         (1, "fastsim-elliptic, second-order march")):
        jobs.append((bname, "20×20", _loop_march, args + (bound, 0, 1)))
    jobs.append(("fastsim-modified", "20×20", _loop_march, args + FASTSIM_MODIFIED_CODES))
    jobs.append(("fastrip", "20×20", _loop_fastrip, args))
    jobs.append(("polach", "-", _loop_polach, c6))
    us = _interleaved_us([(f, x) for _, _, f, x in jobs], n)
    rows = [(name, grid, t) for (name, grid, _, _), t in zip(jobs, us)]
    base = rows[2][2]
    out = ["## Creep forces per contact (time-stepping path)\n",
           "The totals kernels the force callback calls, each from a numba loop over 2000",
           "hunting-like contacts (a, b 3-7 mm, fn 30-80 kN, ξ, η ~ 1-2 ‰, φ ~ 0.3 1/m), one core;",
           "median of 15 rounds, the kernels timed in turn within each round. FASTSIM marches",
           "its strips side by side (vectorised, from 12 strips on; wheelrail/_fastsim_kernels.py,",
           "`_march_lanes`); the rows \"strips one by one\" time its scalar march on the same",
           "contacts, the path below 12 strips.",
           "Aim: ≤ 3 µs per contact for FASTSIM 20×20.\n",
           "| method | grid | µs per call | relative to FASTSIM 20×20 |", "|---|---|---:|---:|"]
    for name, grid, us in rows:
        out.append(f"| {name} | {grid} | {us:.3f} | {us / base:.2f} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(run())
