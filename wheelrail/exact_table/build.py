"""Building a table of the exact theory: node values from extrapolated exact solves.

One job per aspect-ratio node (:func:`ab_nodes`): the creepage coefficients of the linear
theory at that a/b (:func:`wheelrail.linear_theory.creepage_coefficients`), then, for every
direction of the quarter sphere, a ramp over the interior t nodes of extrapolated exact solves
(:meth:`wheelrail.exact.ExactSolver.solve_hertz` with ``extrapolate=True``, each solve
warm-started from the previous one of the ramp); the row ``t = 0`` is the linear theory and the
row ``t = 1`` full sliding (:func:`full_sliding`). :func:`build` runs the jobs in this process or
on Dask workers and returns the arrays that :class:`wheelrail.exact_table.ExactTable` reads.
"""
from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from .. import _checks
from ..linear_theory import creepage_coefficients

#: default grid of the table (module doc of wheelrail.exact_table), the shipped table's: ``nbe``
#: uniform beta nodes (step pi/(nbe - 1)) and ``pole_split`` more in the step next to each pole,
#: where full sliding's forces bend within a step at small a/b (:func:`beta_nodes`); the nodes at
#: a/b below ``fine_below`` (the twenty from 0.05 to 5.74) are solved on ``fine_mesh`` and twice
#: it: there the 20/40 extrapolation is up to 0.044 mu fn (a/b < 0.35) and 0.005 mu fn (along the
#: study's hunting cycles) off the converged one (docs/validation/exact_table.md, "Accuracy")
DEFAULT_GRID = dict(nab=25, ab_range=(0.05, 20.0), nt=29, nth=17, nbe=49, pole_split=1, mesh=20,
                    fine_below=6.0, fine_mesh=40)
#: size and load of the contact the nodes are solved for (any: the normalised forces depend on
#: a/b, nu and the scaled creepages only, tests/wheelrail/test_exact_table.py)
SQRT_AB, FN, MU, E = 5e-3, 60e3, 0.3, 2.1e11
#: force-based stopping test of the node solves (ExactSolver.solve_tangential's ``ftol``:
#: force change of the last step below 1e-5 mu fn; errors up to 7e-6 mu fn in its study)
FTOL = 1e-5
#: file format version of the table's .npz
FORMAT = 3


def ab_values(nab, ab_range):
    lo, hi = ab_range
    return np.exp(np.linspace(math.log(lo), math.log(hi), nab))


def beta_nodes(nbe: int, pole_split: int = 0) -> np.ndarray:
    """The beta nodes in [-pi/2, pi/2], ascending: ``nbe`` uniform ones (step pi/(nbe - 1), odd
    ``nbe`` so that beta = 0 is one) and ``pole_split`` more splitting evenly the step next to
    each pole. The set is symmetric about 0, as the table's folds need."""
    step = math.pi / (nbe - 1)
    be = [-0.5 * math.pi + k * step for k in range(nbe)]
    for j in range(1, pole_split + 1):
        h = 0.5 * math.pi - j * step / (pole_split + 1)
        be += [-h, h]
    return np.array(sorted(be))


def is_pole(be) -> bool:
    return abs(abs(be) - 0.5 * math.pi) < 1e-12


def directions(nth, beta):
    """Table nodes (ith, ibe) of the quarter sphere and their unit vectors (xi', eta', phi') for
    ``nth`` uniform theta in [0, pi/2] and the nodes ``beta`` (:func:`beta_nodes`): a pole
    once (ith = 0), every other beta row at all nth theta."""
    dth = 0.5 * math.pi / (nth - 1)
    out = []
    for ibe, be in enumerate(np.asarray(beta, dtype=float)):
        for ith in range(1 if is_pole(be) else nth):
            th = ith * dth
            out.append((ith, ibe, (math.cos(be) * math.cos(th), math.cos(be) * math.sin(th),
                                   math.sin(be))))
    return out


def linear_limit(d, c):
    """Q at t = 0: the linear theory, (Fx, Fy, Mz) normalised per unit scaled magnitude, for
    unit directions ``d`` (..., 3) and coefficients ``c = (C11, C22, C23, C33)``."""
    d = np.asarray(d, dtype=float)
    c11, c22, c23, c33 = c
    cp = spin_coefficient(c23, c33)
    return np.stack([-3.0 * d[..., 0], -3.0 * (d[..., 1] + (c23 / cp) * d[..., 2]),
                     3.0 * (c23 / c22) * d[..., 1] - 3.0 * (c33 / cp) * d[..., 2]], axis=-1)


def spin_coefficient(c23, c33):
    """C_phi = sqrt(C23^2 + C33^2), the coefficient of the scaled spin: in the linear theory
    neither Fy nor Mz changes faster than 3 per unit scaled spin at any a/b (C23 dominates at
    large a/b, C33 at small)."""
    return math.hypot(c23, c33)


def full_sliding(ab, d, c, n_rho=160, n_psi=640):
    """Q at t = 1: totals of full sliding ``p = -mu pn s / |s|`` with the rigid slip of the
    directions ``d`` (..., 3) of the scaled creepages on the Hertz ellipse of ratio ``ab``
    (elliptic polar coordinates ``(rho cos psi, rho sin psi)`` with ``rho = sin(alpha)``:
    Gauss-Legendre in alpha, where Hertz's pressure times the area element is smooth, and the
    midpoint rule in psi); normalised as the table (Fx, Fy by mu fn, Mz by mu fn sqrt(ab)).
    The spin pole, where the slip direction jumps, limits the accuracy to ~1e-5."""
    c11, c22, c23, c33 = c
    cp = spin_coefficient(c23, c33)
    a, b = math.sqrt(ab), 1.0 / math.sqrt(ab)     # lengths in units of sqrt(ab)
    g, w = np.polynomial.legendre.leggauss(n_rho)
    al = 0.25 * math.pi * (g + 1.0)
    rho = np.sin(al)
    # p / fn dA = 3 / (2 pi) sqrt(1 - rho^2) rho drho dpsi, drho = cos(alpha) dalpha
    wr = 0.25 * math.pi * w * rho * np.cos(al) ** 2 * 3.0 / (2.0 * math.pi)
    psi = (np.arange(n_psi) + 0.5) * (2.0 * math.pi / n_psi)
    X = a * np.outer(rho, np.cos(psi))
    Y = b * np.outer(rho, np.sin(psi))
    W = wr[:, None] * (2.0 * math.pi / n_psi)
    d = np.asarray(d, dtype=float)
    out = np.empty(d.shape)
    for idx in np.ndindex(d.shape[:-1]):
        # creepages per unit scaled value, at G ab = 3 mu fn (only directions matter)
        xi, eta, phi = d[idx][0] / c11, d[idx][1] / c22, d[idx][2] / cp
        wx = xi - phi * Y
        wy = eta + phi * X
        n = np.hypot(wx, wy)
        n[n == 0.0] = np.inf
        ux, uy = wx / n, wy / n
        out[idx] = (-(W * ux).sum(), -(W * uy).sum(), -(W * (X * uy - Y * ux)).sum())
    return out


def ab_nodes(ab: float, nu: float, nt: int, nth: int, nbe: int, mesh: int = 20,
             progress: Callable[[int, int], None] | None = None,
             pole_split: int = DEFAULT_GRID["pole_split"], beta=None) -> dict:
    """Node values Q (nt, nth, nb, 3) at one a/b (module doc) on the nb beta nodes
    ``beta_nodes(nbe, pole_split)`` (or the given ``beta``: each direction's ramp is solved on
    its own, so a subset of rows is what a full job computes there), the coefficients C (4,),
    the number of solves and of solves that missed their tolerance, and the wall time."""
    from ..exact import ExactSolver

    t0 = time.perf_counter()
    lc = creepage_coefficients(ab, nu)
    c = (lc.c11, lc.c22, lc.c23, lc.c33)
    solver = ExactSolver(E=E, nu=nu)
    a, b = SQRT_AB * math.sqrt(ab), SQRT_AB / math.sqrt(ab)
    k = solver.G * a * b / (3.0 * MU * FN)
    cp = spin_coefficient(c[2], c[3])
    beta = beta_nodes(nbe, pole_split) if beta is None else np.asarray(beta, dtype=float)
    dirs = directions(nth, beta)
    Q = np.full((nt, nth, beta.size, 3), np.nan)
    missed = 0
    for n, (ith, ibe, d) in enumerate(dirs):
        res = None
        for it in range(1, nt - 1):
            t = it / (nt - 1)
            r = t / (1.0 - t)
            xi, eta, phi = (r * d[0] / (c[0] * k), r * d[1] / (c[1] * k),
                            r * d[2] / (cp * k * SQRT_AB))
            res = solver.solve_hertz(a, b, FN, xi, eta, phi, mu=MU, grid=(mesh, mesh),
                                     extrapolate=True, init=res, maxit=5000, ftol=FTOL,
                                     on_fail="return")
            missed += not res.converged
            Q[it, ith, ibe] = np.array([res.fx, res.fy, res.mz / SQRT_AB]) / (MU * FN * t)
        dv = np.array(d)
        Q[0, ith, ibe] = linear_limit(dv, c)
        Q[nt - 1, ith, ibe] = full_sliding(ab, dv, c)
        if progress:
            progress(n + 1, len(dirs))
    for ibe in range(beta.size):                   # poles: one direction for every theta
        if is_pole(beta[ibe]):
            Q[:, :, ibe] = Q[:, :1, ibe]
    return dict(ab=float(ab), Q=Q, C=np.array(c), solves=len(dirs) * (nt - 2),
                missed=missed, seconds=time.perf_counter() - t0)


def node_meshes(abv, mesh, fine_below, fine_mesh):
    """Coarse grid n of each a/b node's n/2n extrapolated solves."""
    return np.where(np.asarray(abv) < fine_below, fine_mesh, mesh).astype(int)


def build(nu: float, *, nab=None, ab_range=None, nt=None, nth=None, nbe=None, pole_split=None,
          mesh=None, fine_below=None, fine_mesh=None, scheduler: str | None = None,
          progress: Callable[[str], None] | None = print) -> dict:
    """Arrays of a table for Poisson's ratio ``nu`` (grid defaults :data:`DEFAULT_GRID`); jobs
    (one per a/b node) in this process, or on the Dask cluster at ``scheduler``."""
    g = dict(DEFAULT_GRID)
    for key, v in dict(nab=nab, ab_range=ab_range, nt=nt, nth=nth, nbe=nbe, pole_split=pole_split,
                       mesh=mesh, fine_below=fine_below, fine_mesh=fine_mesh).items():
        if v is not None:
            g[key] = v
    nu = _checks.in_range("nu", nu, 0.0, 0.5, hi_open=True)
    nab = _checks.integer("nab", g["nab"], 4, 200)
    nt = _checks.integer("nt", g["nt"], 4, 200)
    nth = _checks.integer("nth", g["nth"], 3, 200)
    nbe = _checks.integer("nbe", g["nbe"], 5, 401)
    pole_split = _checks.integer("pole_split", g["pole_split"], 0, 16)
    mesh = _checks.integer("mesh", g["mesh"], 4, 256)
    fine_mesh = _checks.integer("fine_mesh", g["fine_mesh"], 4, 256)
    fine_below = _checks.in_range("fine_below", g["fine_below"], 0.0, 1000.0)
    if (nbe - 1) % 2:
        raise ValueError(f"nbe must be odd (beta = 0 a node), got {nbe}")
    lo, hi = (float(v) for v in g["ab_range"])
    if not (0.001 <= lo < hi <= 1000.0):
        raise ValueError(f"ab_range must satisfy 0.001 <= lo < hi <= 1000, got ({lo}, {hi})")
    lin_lo, lin_hi = _linear_range()
    if lo < lin_lo or hi > lin_hi:
        raise ValueError(f"ab_range ({lo}, {hi}) beyond the linear theory's computed range "
                         f"[{lin_lo}, {lin_hi}] (wheelrail.linear_theory.AB_RANGE)")
    abv = ab_values(nab, (lo, hi))
    meshes = node_meshes(abv, mesh, fine_below, fine_mesh)
    t0 = time.perf_counter()
    say = progress or (lambda s: None)
    say(f"exact table: nu = {nu}, {nab} a/b in [{lo}, {hi}], nt = {nt}, nth = {nth}, "
        f"nbe = {nbe} (+ {pole_split} next to each pole), exact solves extrapolated from {mesh}x{mesh} and {2 * mesh}x{2 * mesh} "
        f"({fine_mesh}/{2 * fine_mesh} at a/b < {fine_below:g}): "
        f"{nab * len(directions(nth, beta_nodes(nbe, pole_split))) * (nt - 2)} nodes")
    results = {}

    def done(r):
        results[r["ab"]] = r
        el = time.perf_counter() - t0
        say(f"  a/b = {r['ab']:.4g} done ({len(results)}/{nab}; {r['seconds']:.0f} s, "
            f"{r['missed']} of {r['solves']} solves above tolerance; {el:.0f} s elapsed)")

    if scheduler:
        from distributed import Client, as_completed

        with Client(scheduler) as client:
            futs = [client.submit(ab_nodes, float(v), nu, nt, nth, nbe, int(m), None, pole_split,
                                  pure=False)
                    for v, m in zip(abv, meshes)]
            for f in as_completed(futs):
                done(f.result())
    else:
        for v, m in zip(abv, meshes):
            done(ab_nodes(float(v), nu, nt, nth, nbe, int(m), pole_split=pole_split))
    rs = [results[float(v)] for v in abv]
    return dict(format=np.array(FORMAT), nu=np.array(nu), ab=abv, beta=beta_nodes(nbe, pole_split),
                # float32: rounding 6e-8 of the values, far below the solves' accuracy
                Q=np.stack([r["Q"] for r in rs]).astype(np.float32), C=np.stack([r["C"] for r in rs]),
                mesh=meshes, missed=np.array(sum(r["missed"] for r in rs)),
                solves=np.array(sum(r["solves"] for r in rs)),
                seconds=np.array(time.perf_counter() - t0))


def _linear_range():
    from ..linear_theory import AB_RANGE
    return AB_RANGE


def save(path, arrays: dict) -> None:
    np.savez_compressed(path, **arrays)
