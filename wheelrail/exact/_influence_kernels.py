"""Influence products of the exact solver: kernel tables and FFT convolutions (Kalker 1990,
ch. 5; CONTACT).

Plain arrays and floats, ``@njit(cache=True)``, no scipy; numpy.fft inside nopython code is
provided by rocket-fft. Array layout ``(mx, my)``, first index along the rolling direction x;
element (i, j) has centre ``(x0 + i dx, y0 + j dy)``. Piecewise-constant tractions on
rectangles give the displacement differences at element centres through the
rectangle-integrated Boussinesq/Cerutti coefficients (:mod:`wheelrail.exact.influence`); the
convolution ``u = A * p`` is computed on a doubled grid (zero padding, circulant embedding)
with real FFTs, O(N log N) per product. Steady rolling: slip per unit rolling distance
``s = w - du/dx`` with the first-order difference taken upwind (material enters at the leading
edge ``x = +a``), so ``s = w + B p`` with ``B(k, l) = (A(k, l) - A(k + 1, l)) / dx``.
"""
from __future__ import annotations


import numpy as np
from numba import njit

from .influence import offset_tables


@njit(cache=True)
def kernel_tables(mx, my, ratio, nu, grid_spectra=True):
    """Real-space and spectral kernels for an mx x my grid with dx = 1, dy = ratio, G = 1.

    Returns ``(Bnear, An_hat, Bxx_hat, Bxy_hat, Byy_hat)``. ``Bnear`` (3, 2mx-1, 2my-1) holds the
    steady-rolling slip coefficients xx, xy (= yx), yy for offsets k = -(mx-1)..mx-1,
    l = -(my-1)..my-1 (index k + mx - 1, l + my - 1). They are dimensionless (scale with 1/G).
    The normal kernel spectrum ``An_hat`` scales with dx/G. (The coefficients come from
    :func:`wheelrail.exact.influence.offset_tables`; numba's cache of this function does not
    notice changes there: edit this file too when that one changes.)
    ``grid_spectra`` False: the three slip spectra on the doubled grid are not formed (returned
    with shape (0, 0)); :func:`tang_steady_ws` then forms the spectra it uses from ``Bnear`` (the
    contact box's, as usual, or the whole grid's when the box saves little) in its workspace.
    For callers that build tables for many element ratios (the rungs of
    :func:`exact_totals_ws`'s ladder, and its calls the ladder declines): three FFTs of the
    doubled grid fewer.
    """
    A = offset_tables(mx, my, 1.0, ratio, nu, 1.0)
    Mx = 2 * mx
    My = 2 * my
    Kn = np.zeros((Mx, My))
    Kxx = np.zeros((Mx, My))
    Kxy = np.zeros((Mx, My))
    Kyy = np.zeros((Mx, My))
    Bnear = np.zeros((3, 2 * mx - 1, 2 * my - 1))
    for k in range(-(mx - 1), mx):
        ik = k % Mx
        for l in range(-(my - 1), my):
            il = l % My
            jl = l + my - 1
            Kn[ik, il] = A[0, k + mx, jl]
            bxx = A[1, k + mx, jl] - A[1, k + 1 + mx, jl]
            bxy = A[2, k + mx, jl] - A[2, k + 1 + mx, jl]
            byy = A[3, k + mx, jl] - A[3, k + 1 + mx, jl]
            Kxx[ik, il] = bxx
            Kxy[ik, il] = bxy
            Kyy[ik, il] = byy
            Bnear[0, k + mx - 1, jl] = bxx
            Bnear[1, k + mx - 1, jl] = bxy
            Bnear[2, k + mx - 1, jl] = byy
    if not grid_spectra:
        e = np.empty((0, 0), dtype=np.complex128)
        return Bnear, np.fft.rfft2(Kn), e, e, e
    return (Bnear, np.fft.rfft2(Kn), np.fft.rfft2(Kxx), np.fft.rfft2(Kxy), np.fft.rfft2(Kyy))


@njit(cache=True)
def _fwd(p):
    """2-D real FFT of p zero-padded to (2mx, 2my), skipping the transforms of zero rows."""
    mx, my = p.shape
    return np.fft.fft(np.fft.rfft(p, 2 * my, 1), 2 * mx, 0)


@njit(cache=True)
def _inv(h, mx, my):
    """Inverse of :func:`_fwd`, only the (mx, my) block of the doubled grid is formed."""
    return np.fft.irfft(np.fft.ifft(h, None, 0)[:mx], 2 * my, 1)[:, :my]


@njit(cache=True)
def convolve(p, khat, scale):
    """``scale * (K * p)`` on the mx x my grid."""
    mx, my = p.shape
    return _inv(_fwd(p) * khat, mx, my) * scale


@njit(cache=True)
def steady_slip(px, py, wx, wy, Bxx_hat, Bxy_hat, Byy_hat, scale):
    """Slip per unit rolling distance ``s = w + B p`` (both components), FFT products."""
    mx, my = px.shape
    hx = _fwd(px)
    hy = _fwd(py)
    sx = _inv(Bxx_hat * hx + Bxy_hat * hy, mx, my) * scale + wx
    sy = _inv(Bxy_hat * hx + Byy_hat * hy, mx, my) * scale + wy
    return sx, sy


@njit(cache=True)
def _add_sources(u, idx_i, idx_j, val, n, Koff, mx, my):
    """u += sum_s val_s A(. - x_s): direct sum of a few influence columns (Koff: offsets)."""
    for s in range(n):
        i0 = idx_i[s]
        j0 = idx_j[s]
        c = val[s]
        for i in range(mx):
            row = Koff[i - i0 + mx - 1]
            o = my - 1 - j0
            ui = u[i]
            for j in range(my):
                ui[j] += c * row[j + o]


@njit(cache=True)
def _real_kernel(An_hat, cn, mx, my, Koff):
    """The normal influence coefficients by offset, ``Koff[k + mx - 1, l + my - 1]`` (scaled by
    ``cn``), from their spectrum."""
    Kc = np.fft.irfft2(An_hat, (2 * mx, 2 * my))
    for k in range(-(mx - 1), mx):
        for l in range(-(my - 1), my):
            Koff[k + mx - 1, l + my - 1] = Kc[k % (2 * mx), l % (2 * my)] * cn


@njit(cache=True)
def _slip_into(px, py, wx, wy, Bxx_hat, Bxy_hat, Byy_hat, scale, sx, sy, S):
    """``s = w + scale B p`` into ``sx, sy``: both components transformed together (one batched
    forward and one batched inverse real FFT), the spectral products written into ``S``
    (complex, shape (2, 2 mx, my + 1)) without temporaries."""
    mx, my = px.shape
    P = np.empty((2, mx, my))
    P[0] = px
    P[1] = py
    H = np.fft.fft(np.fft.rfft(P, 2 * my, 2), 2 * mx, 1)
    Mx = H.shape[1]
    K = H.shape[2]
    for i in range(Mx):
        for k in range(K):
            a = H[0, i, k]
            b = H[1, i, k]
            c = Bxy_hat[i, k]
            S[0, i, k] = Bxx_hat[i, k] * a + c * b
            S[1, i, k] = c * a + Byy_hat[i, k] * b
    u = np.fft.irfft(np.fft.ifft(S, None, 1)[:, :mx], 2 * my, 2)
    for i in range(mx):
        for j in range(my):
            sx[i, j] = u[0, i, j] * scale + wx[i, j]
            sy[i, j] = u[1, i, j] * scale + wy[i, j]


@njit(cache=True)
def _nice(n):
    """Smallest integer >= n of the form 2^a 3^b (a fast FFT length)."""
    m = max(n, 1)
    while True:
        k = m
        for f in (2, 3):
            while k % f == 0:
                k //= f
        if k == 1:
            return m
        m += 1


@njit(cache=True)
def _box_spectra(Bnear, mx, my, nbx, nby, Mx, My):
    """Slip-kernel spectra (xx, xy, yy; shape (3, Mx, My // 2 + 1)) for tractions and slips on a
    box of nbx x nby elements, circulant embedding of size Mx x My (>= 2 nbx - 1, 2 nby - 1):
    the offsets |k| < nbx, |l| < nby of ``Bnear``, so the product is exact on the box."""
    Kb = np.zeros((3, Mx, My))
    for c in range(3):
        for k in range(-(nbx - 1), nbx):
            ik = k % Mx
            for l in range(-(nby - 1), nby):
                Kb[c, ik, l % My] = Bnear[c, k + mx - 1, l + my - 1]
    return np.fft.rfftn(Kb, axes=(1, 2))


@njit(cache=True)
def _slip_box(px, py, wx, wy, Kb, i0, j0, nbx, nby, My, scale, sx, sy):
    """``s = w + scale B p`` on the box of rows i0..i0+nbx-1, columns j0..j0+nby-1 (all
    tractions outside it are zero), with the box spectra ``Kb`` of :func:`_box_spectra`:
    one batched forward and one batched inverse real FFT of the box's padded size."""
    Mx = Kb.shape[1]
    P = np.empty((2, nbx, nby))
    for i in range(nbx):
        for j in range(nby):
            P[0, i, j] = px[i0 + i, j0 + j]
            P[1, i, j] = py[i0 + i, j0 + j]
    H = np.fft.fft(np.fft.rfft(P, My, 2), Mx, 1)
    K = H.shape[2]
    for i in range(Mx):
        for k in range(K):
            a = H[0, i, k]
            b = H[1, i, k]
            c = Kb[1, i, k]
            H[0, i, k] = Kb[0, i, k] * a + c * b
            H[1, i, k] = c * a + Kb[2, i, k] * b
    u = np.fft.irfft(np.fft.ifft(H, None, 1)[:, :nbx], My, 2)
    for i in range(nbx):
        for j in range(nby):
            sx[i0 + i, j0 + j] = u[0, i, j] * scale + wx[i0 + i, j0 + j]
            sy[i0 + i, j0 + j] = u[1, i, j] * scale + wy[i0 + i, j0 + j]
