"""A whole Hertzian contact by the exact theory in nopython code: the grid around the ellipse,
NORM and TANG, the element-ratio ladder's rungs (:mod:`wheelrail.exact._ladder`), and the
totals kernels the simulation's force callback calls."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._hertz_kernels import curvatures as hertz_curvatures
from ._influence_kernels import _box_spectra, kernel_tables
from ._ladder import (STENCIL, combine_into, extrapolated_pressure, find_rung, ladder_position,
                      mark_rung, rung_ratio, rung_spectra, rung_views, stencil_weights)
from ._normal_kernels import norm_solve
from ._tangential_kernels import fft_box_of, tang_steady_ws
from ._workspace import box_cache, ladder_of, new_workspace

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
        ok = hertz_pressure(a, b, fn, G, nu, margin, An_hat, pn, 1e-8)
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
def hertz_pressure(a, b, fn, G, nu, margin, An_hat, pn, tol):
    """Discrete NORM of the Hertzian gap ``A x^2 + B y^2`` (the curvatures of the ellipse a, b
    under fn) on :func:`hertz_grid`, total force ``fn``, to ``tol``; ``pn`` (mx, my) holds the
    start (scaled to fn; all zeros: Hertz's ellipsoidal pressure) and the solution. Returns
    whether NORM converged."""
    mx, my = pn.shape
    dx, dy, x0, y0 = hertz_grid(a, b, mx, my, margin)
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
    delta, itn, errn = norm_solve(h, An_hat, dx / G, dx * dy, fn, 0, pn, tol, 1000)
    return errn <= tol


#: NORM's tolerance for a rung of the element-ratio ladder (solved once, kept; Polonsky & Keer's
#: relative pressure change, at the ladder's interpolation error of about 1e-10)
RUNG_NORM_TOL = 1e-10


@njit(cache=True)
def _fill_rung(L, s, k, nu, mx, my, margin, tol=RUNG_NORM_TOL):
    """Solve rung ``k`` of the ladder into slot ``s``: the kernel tables for its element ratio
    and the unit problem's pressure ``P = pn a b / fn`` (a = 1, fn = 1, G = 1: ``P`` depends on
    the ratio alone; NORM to ``tol`` from the neighbours' pressures extrapolated,
    :func:`wheelrail.exact._ladder.extrapolated_pressure`). Returns whether NORM converged (else
    the slot records the rung as failed, so that the calls that need it decline at once)."""
    r = rung_ratio(k)
    tabs = kernel_tables(mx, my, r, nu, False)
    hdr, Bn, P = rung_views(L, s, mx, my)
    Bn[:, :, :] = tabs[0]
    # NORM's start: the kept neighbours extrapolated, else (all zeros) Hertz's pressure
    P[:, :] = 0.0
    extrapolated_pressure(L, k, nu, mx, my, P)
    b = r * my / mx
    if not hertz_pressure(1.0, b, 1.0, 1.0, nu, margin, tabs[1], P, tol):
        mark_rung(L, s, k, nu, mx, my, -1.0)     # remembered: not solved again
        return False
    P *= b
    mark_rung(L, s, k, nu, mx, my)
    return True


@njit(cache=True)
def ladder_start(W, a, b, fn, mx, my, nu, margin, pn):
    """The Hertzian contact's kernel and pressure from the element-ratio ladder in ``W``
    (:mod:`wheelrail.exact._ladder`, cubic in log r between the rungs k - 1 .. k + 2): ``pn``
    set to the interpolated pressure for ``fn`` (cut at zero, where an element enters the
    contact between rungs, and scaled back to ``fn``), the interpolated ``Bnear`` returned and
    its box spectra (the box TANG will use) written into W's spectra cache. An empty array,
    ``pn`` untouched, when ``W`` has no ladder, the ratio is off it or a rung's NORM failed
    (``pn`` zeroed when the load's scale is not finite);
    an empty array with ``pn`` set to the interpolated pressure (NORM's start) when the rungs'
    contact sets differ: an element enters the contact between them, where the pressure is
    not smooth in the ratio (a kink; the interpolation's error there is O(delta), not
    O(delta^4))."""
    none = np.empty((0, 1, 1))
    L = ladder_of(W, mx, my)
    if L.shape[0] == 0:
        return none
    k, w, ok = ladder_position(a, b, mx, my)
    if not ok:
        return none
    sl = np.empty(STENCIL, dtype=np.int64)
    for t in range(STENCIL):
        s, state = find_rung(L, k - 1 + t, k - 1, nu, mx, my)
        if s < 0 or state == -1:
            return none                    # no slot to spare, or the rung's NORM failed before
        if state == 0 and not _fill_rung(L, s, k - 1 + t, nu, mx, my, margin):
            return none
        sl[t] = s
    c = stencil_weights(w)
    h0, B0, P0 = rung_views(L, sl[0], mx, my)
    h1, B1, P1 = rung_views(L, sl[1], mx, my)
    h2, B2, P2 = rung_views(L, sl[2], mx, my)
    h3, B3, P3 = rung_views(L, sl[3], mx, my)
    n = mx * my
    smooth = True
    for i in range(mx):
        for j in range(my):
            q = P0[i, j] > 0.0
            if (P1[i, j] > 0.0) != q or (P2[i, j] > 0.0) != q or (P3[i, j] > 0.0) != q:
                smooth = False
    combine_into(pn.reshape(n), P0.reshape(n), P1.reshape(n), P2.reshape(n), P3.reshape(n), c)
    tot = 0.0
    for i in range(mx):
        for j in range(my):
            if pn[i, j] < 0.0:
                pn[i, j] = 0.0
            tot += pn[i, j]
    dx, dy, x0, y0 = hertz_grid(a, b, mx, my, margin)
    scale = fn / (tot * dx * dy)
    if not (scale > 0.0 and math.isfinite(scale)):
        pn[:, :] = 0.0
        return none
    pn *= scale
    if not smooth:
        return none
    Bnear = np.empty(B0.shape)
    nb = B0.size
    combine_into(Bnear.reshape(nb), B0.reshape(nb), B1.reshape(nb), B2.reshape(nb),
                 B3.reshape(nb), c)
    i0, j0, nbx, nby, Mx, My, usebox = fft_box_of(pn, False)
    data, same = box_cache(Bnear, mx, my, i0, j0, nbx, nby, Mx, My, W)
    if data.shape[0] > 0 and not same:
        # the spectra are linear in the kernel: the rungs' spectra combined
        K0 = rung_spectra(L, sl[0], mx, my, nbx, nby, Mx, My)
        K1 = rung_spectra(L, sl[1], mx, my, nbx, nby, Mx, My)
        K2 = rung_spectra(L, sl[2], mx, my, nbx, nby, Mx, My)
        K3 = rung_spectra(L, sl[3], mx, my, nbx, nby, Mx, My)
        if K0.shape[0] > 0 and K1.shape[0] > 0 and K2.shape[0] > 0 and K3.shape[0] > 0:
            nk = K0.size
            combine_into(data.reshape(nk), K0.reshape(nk), K1.reshape(nk), K2.reshape(nk),
                         K3.reshape(nk), c)
        else:
            data[:, :, :] = _box_spectra(Bnear, mx, my, nbx, nby, Mx, My)
    return Bnear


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
    DX, DF, Mt, state, W = new_workspace(mx, my, TOTALS_MEMORY, False)
    # TANG's rows alone: no ladder (one call solves NORM on its own tables)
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
    :data:`TOTALS_MEMORY`) hold the last solution of this contact and are updated. The kernel
    tables and the pressure come from the element-ratio ladder in ``W``'s last rows
    (:func:`ladder_start`, :mod:`wheelrail.exact._ladder`: NORM's discrete solution is
    ``fn / (a b)`` times a function of the element ratio alone, solved once per rung and
    interpolated, within about 1e-9 of the pressure's maximum); where the ladder declines (a
    kink, a ratio off its range, a rung whose NORM failed, ``W`` without ladder rows) the call
    forms its own tables and NORM starts from the ladder's interpolation or the last pressure
    scaled to ``fn``. TANG starts from the last tractions
    with the kept Anderson pairs and the multi-secant predictor of :func:`tang_steady_ws`. All
    zeros = no history: a cold start of TANG. The result is the discrete solution to the
    solver's tolerance whatever the start (TANG max step 1e-6 of max |p|: the forces of a warm
    and a cold solve differ by ~1e-7 mu fn, ``make bench``'s stopping-test study), but not
    bit-identical to a cold solve or to :func:`exact_totals` (its own tables and NORM). A
    warm start that does not converge is retried cold; NaN forces (and a cleared workspace,
    the ladder kept) only when the cold solve fails too.
    ``fn <= 0`` (no contact) gives zeros and clears the workspace, a non-finite ``fn`` NaN.
    ``ftol`` > 0 adds TANG's force-step stopping test (:func:`tang_steady_ws`: stop also when
    the step's force change is <= ftol mu fn; BENCHMARKS.md, exact theory, its force errors):
    fewer iterations for a bounded force error; 0 (the default) keeps the max-step test alone.
    """
    if not math.isfinite(fn):
        _clear(pn, px, py, state)
        return np.nan, np.nan, np.nan
    if fn <= 0.0:
        _clear(pn, px, py, state)
        return 0.0, 0.0, 0.0
    margin = max(0.1, 2.0 / min(mx, my))
    e = np.empty((0, 0), dtype=np.complex128)
    for attempt in range(2):
        warm = pn.sum() > 0.0
        Bnear = ladder_start(W, a, b, fn, mx, my, nu, margin, pn)
        if Bnear.shape[0] == 3:
            fx, fy, mz, it, res, ok = solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, nu, margin,
                                                     Bnear, e, e, e, e, pn, px, py, DX, DF, Mt,
                                                     state, W, False, 1e-6, 2000, 3.0,
                                                     TOTALS_MEMORY, 1.0 / 6.0, ftol)
        else:
            # this call's own tables, without the grid's slip spectra, which TANG forms only
            # where the contact box does not save (kernel_tables), and NORM from pn (the last
            # call's pressure or the ladder's interpolation)
            Bnear, An_hat, Bxx_hat, Bxy_hat, Byy_hat = kernel_tables(mx, my, (b * mx) / (a * my),
                                                                     nu, False)
            fx, fy, mz, it, res, ok = solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, nu, margin,
                                                     Bnear, An_hat, Bxx_hat, Bxy_hat, Byy_hat,
                                                     pn, px, py, DX, DF, Mt, state, W, True,
                                                     1e-6, 2000, 3.0, TOTALS_MEMORY, 1.0 / 6.0,
                                                     ftol)
        if ok:
            return fx, fy, mz
        _clear(pn, px, py, state)
        if not warm:
            break
    return np.nan, np.nan, np.nan
