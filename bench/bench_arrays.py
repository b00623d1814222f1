"""Arrays in, arrays out: per-contact cost of one ``wheelrail.creep_forces`` call on arrays
against the method's nopython totals kernel called from a numba loop over the same contacts.

Contacts: 10 000 random Hertzian contacts (a, b in 3-8 mm, fn 20-80 kN, |xi|, |eta| <= 3e-3,
|phi| <= 2 1/m, mu = 0.3; the exact solver 200 of them), 20×20 grids. The array call includes
validation, broadcasting, the slip scaling of saturating methods and the result check; the
kernel loop only the kernel, with mu, G, nu and the grid
as run-time arguments (as a simulation's callback passes them). Time = median of 7 repetitions (3 for the exact solver).
"""
from __future__ import annotations

import time

import numpy as np
from numba import njit

import wheelrail
from wheelrail import kernels as K
from wheelrail.creep import E_STEEL as E
from wheelrail.creep import NU_STEEL as NU

G = E / (2 * (1 + NU))
MU, M = 0.3, 20


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_linear(a, b, fn, xi, eta, phi, mu, g, nu, mx, my):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.linear_totals(a[k], b[k], xi[k], eta[k], phi[k], g, nu)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_fastsim(a, b, fn, xi, eta, phi, mu, g, nu, mx, my, bound):
    w = np.empty((K.LANE_ROWS, my))          # one workspace, as the force callback keeps it
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.fastsim_totals_ws(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu, g, nu, mx,
                                         my, bound, 0, w)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_exact(a, b, fn, xi, eta, phi, mu, g, nu, mx, my):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.exact_totals(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu, g, nu, mx, my)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_fastsim_flex(a, b, fn, xi, eta, phi, mu, g, nu, mx, my, bound, flex, march):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.fastsim_totals_march(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu, g, nu,
                                            mx, my, bound, flex, march)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_polach(a, b, fn, xi, eta, phi, mu, g, nu, mx, my):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.polach_totals(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu, g, nu)
        s += fx + fy + mz
    return s


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_fastrip(a, b, fn, xi, eta, phi, mu, g, nu, mx, my):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = K.fastrip_totals(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu, g, nu, mx, my)
        s += fx + fy + mz
    return s


#: method -> (kernel loop, its extra arguments, number of contacts)
LOOPS = {
    "linear": (_loop_linear, (), 10_000),
    "fastsim": (_loop_fastsim, (0,), 10_000),
    "fastsim-elliptic": (_loop_fastsim, (1,), 10_000),
    "exact": (_loop_exact, (), 200),
    "fastsim-modified": (_loop_fastsim_flex, (1, 2, 1), 10_000),
    "polach": (_loop_polach, (), 10_000),
    "fastrip": (_loop_fastrip, (), 10_000),
}


def contacts(n, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(3e-3, 8e-3, n), rng.uniform(3e-3, 8e-3, n), rng.uniform(2e4, 8e4, n),
            rng.uniform(-3e-3, 3e-3, n), rng.uniform(-3e-3, 3e-3, n), rng.uniform(-2, 2, n))


def _median_time(f, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def measure(method):
    loop, extra, n = LOOPS[method]
    c = contacts(n)
    reps = 3 if method == "exact" else 7
    kw = dict(mu=MU, E=E, nu=NU, method=method, grid=(M, M))
    wheelrail.creep_forces(*(v[:2] for v in c), **kw)          # JIT warm-up
    run_args = (MU, G, NU, M, M) + extra          # run-time values, as a simulation passes them
    loop(*(v[:2] for v in c), *run_args)
    t_arr = _median_time(lambda: wheelrail.creep_forces(*c, **kw), reps) / n
    t_ker = _median_time(lambda: loop(*c, *run_args), reps) / n
    return n, t_arr, t_ker


def run() -> str:
    out = ["## Arrays in, arrays out: per-contact cost\n",
           "One `creep_forces` call on arrays of contacts against the method's nopython totals",
           "kernel in a numba loop over the same contacts (random Hertzian contacts, 20×20",
           "grids; median of repeated calls).\n",
           "| method | contacts | array call µs/contact | kernel µs/contact | ratio |",
           "|---|---:|---:|---:|---:|"]
    for method in LOOPS:
        if method not in wheelrail.methods():
            continue
        n, ta, tk = measure(method)
        out.append(f"| {method} | {n} | {ta * 1e6:.3f} | {tk * 1e6:.3f} | {ta / tk:.2f} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(run())
