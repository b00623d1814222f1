"""A whole Hertzian contact by the exact theory in nopython code: the grid around the ellipse,
NORM and TANG, and the totals kernels the simulation's force callback calls."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._hertz_kernels import curvatures as hertz_curvatures
from ._influence_kernels import kernel_tables
from ._normal_kernels import norm_solve
from ._tangential_kernels import tang_steady_ws
from ._workspace import new_workspace

#: Anderson memory of :func:`exact_totals` and :func:`exact_totals_ws`
TOTALS_MEMORY = 20


@njit(cache=True)
def hertz_grid(a, b, mx, my, margin):
    """Element size and first centre of the grid over [-(1+margin)a, (1+margin)a] x (same for b)."""
    hx = (1.0 + margin) * a
    hy = (1.0 + margin) * b
    dx = 2.0 * hx / mx
    dy = 2.0 * hy / my
    return dx, dy, -hx + 0.5 * dx, -hy + 0.5 * dy


@njit(cache=True)
def solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, nu, margin, Bnear, An_hat, Bxx_hat, Bxy_hat,
                   Byy_hat, pn, px, py, DX, DF, Mt, state, W, solve_pn, tol, maxit, alpha,
                   memory, spin_shift, ftol=0.0):
    """Whole exact-theory contact in nopython code (for the simulation's force callback).

    Gap ``A x^2 + B y^2`` with the curvatures of the Hertz ellipse (a, b, fn); discrete NORM for
    ``fn`` (skipped when ``solve_pn`` is False: ``pn`` is then reused, e.g. unchanged a, b, fn);
    steady-rolling TANG warm-started from ``px, py``. The kernel arrays come from
    :func:`kernel_tables` for ``ratio = dy / dx = (b mx) / (a my)``; the caller keeps them while the grid
    shape and that ratio are unchanged. Returns ``(fx, fy, mz, iterations, residual, converged)``;
    ``converged`` False (never a silent result) when NORM or TANG did not reach ``tol``.
    ``spin_shift``: see :meth:`wheelrail.exact.ExactSolver.solve_tangential` (1/6 there).
    ``ftol``: optional force-weighted stopping test of :func:`tang_steady_ws` (0: off).
    ``DX, DF, Mt, state, W``: workspace kept between calls (see :func:`tang_steady_ws`);
    allocate with :func:`new_workspace`. NORM starts from the ``pn`` passed in (scaled to fn):
    on a grid scaled with a, b the previous pressure is a good start; all zeros: Hertz's.
    """
    mx, my = pn.shape
    dx, dy, x0, y0 = hertz_grid(a, b, mx, my, margin)
    dA = dx * dy
    ok = True
    if solve_pn:
        Estar = G / (1.0 - nu)  # E / (2 (1 - nu^2)) with E = 2 G (1 + nu)
        A, B = hertz_curvatures(a, b, fn, Estar)
        if pn.sum() <= 0.0:
            # start from Hertz's ellipsoidal pressure, close to the discrete solution
            p0 = 1.5 * fn / (math.pi * a * b)
            for i in range(mx):
                xr = (x0 + i * dx) / a
                for j in range(my):
                    yr = (y0 + j * dy) / b
                    q = 1.0 - xr * xr - yr * yr
                    pn[i, j] = p0 * math.sqrt(q) if q > 0.0 else 0.0
        h = np.empty((mx, my))
        for i in range(mx):
            xi_ = x0 + i * dx
            for j in range(my):
                yj = y0 + j * dy
                h[i, j] = A * xi_ * xi_ + B * yj * yj
        delta, itn, errn = norm_solve(h, An_hat, dx / G, dA, fn, 0, pn, 1e-8, 1000)
        if errn > 1e-8:
            ok = False
    wx = np.empty((mx, my))
    wy = np.empty((mx, my))
    g = np.empty((mx, my))
    inc = np.empty((mx, my), dtype=np.bool_)
    for i in range(mx):
        xc = x0 + i * dx
        for j in range(my):
            yc = y0 + j * dy
            wx[i, j] = xi - phi * yc
            wy[i, j] = eta + phi * (xc + spin_shift * dx)
            g[i, j] = mu * pn[i, j]
            inc[i, j] = pn[i, j] > 0.0
    it, res, conv, adh = tang_steady_ws(wx, wy, g, inc, True, px, py, Bnear, Bxx_hat, Bxy_hat,
                                        Byy_hat, 1.0 / G, alpha, memory, tol, maxit, DX, DF, Mt,
                                        state, W, ftol)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for i in range(mx):
        xc = x0 + i * dx
        for j in range(my):
            yc = y0 + j * dy
            fx += px[i, j]
            fy += py[i, j]
            mz += xc * py[i, j] - yc * px[i, j]
    return fx * dA, fy * dA, mz * dA, it, res, conv and ok


@njit(cache=True)
def exact_totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my):
    """Stateless exact-theory totals ``(fx, fy, mz)`` of one Hertzian contact, nopython.

    Same signature as the other methods' ``*_totals`` kernels (for the simulation's force
    callback): builds the influence tables for this grid and ellipse,
    solves NORM from Hertz's pressure and TANG from zero, default tolerances (TANG 1e-6, NORM
    1e-8), CONTACT's spin offset 1/6, margin ``max(0.1, 2/min(mx, my))``. For repeated calls
    prefer :func:`exact_totals_ws` (a kept workspace: warm start).
    Returns NaN forces when the iteration did not converge (2000 iterations) -- a loud signal
    in the caller, never a silently wrong number. ``fn <= 0`` gives zeros.
    """
    pn = np.zeros((mx, my))
    px = np.zeros((mx, my))
    py = np.zeros((mx, my))
    DX, DF, Mt, state, W = new_workspace(mx, my, TOTALS_MEMORY)
    return exact_totals_ws(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, pn, px, py, DX, DF, Mt,
                           state, W)


@njit(cache=True)
def _clear(pn, px, py, state):
    pn[:, :] = 0.0
    px[:, :] = 0.0
    py[:, :] = 0.0
    state[:] = 0


@njit(cache=True)
def exact_totals_ws(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, pn, px, py, DX, DF, Mt, state,
                    W, ftol=0.0):
    """:func:`exact_totals` warm-started from a caller-kept workspace (time stepping).

    ``pn, px, py`` (mx, my) and ``DX, DF, Mt, state, W`` (:func:`new_workspace` with memory
    :data:`TOTALS_MEMORY`) hold the last solution of this contact and are updated: NORM starts
    from the last pressure scaled to ``fn`` (the grid is scaled with a, b, so for a Hertzian gap
    it is the discrete solution up to the change of a/b), TANG from the last tractions with the
    kept Anderson pairs and the multi-secant predictor of :func:`tang_steady_ws`. All zeros = no
    history: a cold start, the same solve as :func:`exact_totals`. The result is the discrete
    solution to the solver's tolerance whatever the start (TANG max step 1e-6 of max |p|: the
    forces of a warm and a cold solve differ by ~1e-7 mu fn, ``make bench``'s stopping-test
    study), but not bit-identical to a cold solve. A warm start that does not converge is
    retried cold; NaN forces (and a cleared workspace) only when the cold solve fails too.
    ``fn <= 0`` (no contact) gives zeros and clears the workspace.
    ``ftol`` > 0 adds TANG's force-step stopping test (:func:`tang_steady_ws`: stop also when
    the step's force change is <= ftol mu fn; BENCHMARKS.md, exact theory, its force errors):
    fewer iterations for a bounded force error; 0 (the default) keeps the max-step test alone.
    """
    if fn <= 0.0:
        _clear(pn, px, py, state)
        return 0.0, 0.0, 0.0
    margin = max(0.1, 2.0 / min(mx, my))
    # the element ratio follows a / b, so the tables are rebuilt every call: without the grid's
    # slip spectra, which TANG forms only where the contact box does not save (kernel_tables)
    Bnear, An_hat, Bxx_hat, Bxy_hat, Byy_hat = kernel_tables(mx, my, (b * mx) / (a * my), nu,
                                                             False)
    for attempt in range(2):
        warm = pn.sum() > 0.0
        fx, fy, mz, it, res, ok = solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, nu, margin, Bnear,
                                                 An_hat, Bxx_hat, Bxy_hat, Byy_hat, pn, px, py,
                                                 DX, DF, Mt, state, W, True, 1e-6, 2000, 3.0,
                                                 TOTALS_MEMORY, 1.0 / 6.0, ftol)
        if ok:
            return fx, fy, mz
        _clear(pn, px, py, state)
        if not warm:
            break
    return np.nan, np.nan, np.nan
