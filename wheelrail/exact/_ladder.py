"""The element-ratio ladder of :func:`wheelrail.exact._hertz_contact.exact_totals_ws`: the
Hertzian contact's kernel tables and normal pressure, kept for element ratios on a geometric
ladder and interpolated between the four rungs around each call's ratio.

Why it is exact enough. On a grid scaled with the ellipse (a, b), the discrete NORM problem
of a Hertzian gap is self-similar: the pressure is ``pn = fn / (a b) P(r)`` with ``P`` a
function of the element ratio ``r = dy / dx`` alone (as Hertz's own solution, Johnson,
Contact Mechanics, 1985, sec. 4.2: the influence coefficients of dx x dy rectangles are
``dx / G`` times a function of ``r``, Kalker 1990, sec. 5.2, and the gap's curvatures scale
as ``fn / (E* a^3)``). The slip kernel ``Bnear`` (G = 1, dx = 1) is a function of ``r`` and nu
alone. Both are smooth in ``r``: cubic Lagrange interpolation in ``log r`` on rungs
:data:`LADDER_DELTA` apart (continuous: it passes through every rung) errs by
``O(delta^4)``: at 0.02 the pressure by about 1e-10 of its maximum (test
``test_ladder_interpolation_converges``, a convergence study in delta). Each rung is solved
once, NORM to 1e-10 from the pressures of the rungs kept next to it extrapolated (about 5
conjugate-gradient steps instead of about 22 from Hertz's pressure): a function of its index,
``nu`` and the grid to a few times that tolerance. The ladder's pressure is within 1e-9 of
the pressure solved at the call's own ratio, its forces within 1e-9 mu fn, far below TANG's
tolerance, and what the cache holds changes the time of a call and its pressure by no more
than about 5e-10 of its maximum.

Layout: :data:`LADDER_SLOTS` rungs after the TANG workspace rows (``W[WS_WROWS:]``, flat),
each :func:`rung_len` doubles: a header (index, nu, mx, my, valid; the box of its spectra),
the box spectra of ``Bnear`` for the last box asked (complex, as
:func:`wheelrail.exact._influence_kernels._box_spectra`), ``Bnear`` (3, 2mx - 1, 2my - 1) and
``P`` (mx, my).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._influence_kernels import _box_spectra

#: log spacing of the ladder's element ratios (test_ladder_interpolation_converges)
LADDER_DELTA = 0.02
#: rungs a call interpolates between: k - 1 .. k + 2 around its ratio's interval (k, k + 1)
STENCIL = 4
#: rungs kept per workspace (one more than a stencil: a ratio that moves to the next interval
#: and back fills one rung, not four)
LADDER_SLOTS = 5
_LHDR = 16


@njit(cache=True)
def _sizes(mx, my):
    """Doubles of a rung's Bnear, P and box-spectra capacity (even; any box :func:`_fft_box`
    picks: the whole doubled grid, or a padded box of area < 0.9 of it)."""
    nb = 3 * (2 * mx - 1) * (2 * my - 1)
    npn = mx * my
    nk = 2 * 3 * (2 * mx * my + 4 * mx + 4 * my)
    return nb, npn, nk


@njit(cache=True)
def rung_len(mx, my):
    """Doubles of one rung (even, so that every rung's complex spectra stay aligned)."""
    nb, npn, nk = _sizes(mx, my)
    n = _LHDR + nk + nb + npn
    return n + (n % 2)


@njit(cache=True)
def ladder_len(mx, my):
    """Doubles of the whole ladder (:data:`LADDER_SLOTS` rungs)."""
    return LADDER_SLOTS * rung_len(mx, my)


@njit(cache=True)
def rung_views(L, s, mx, my):
    """Views ``(hdr, Bnear, P)`` of rung slot ``s`` of the flat ladder ``L``."""
    nb, npn, nk = _sizes(mx, my)
    o = s * rung_len(mx, my)
    hdr = L[o:o + _LHDR]
    o += _LHDR + nk
    Bn = L[o:o + nb].reshape((3, 2 * mx - 1, 2 * my - 1))
    o += nb
    P = L[o:o + npn].reshape((mx, my))
    return hdr, Bn, P


@njit(cache=True)
def ladder_position(a, b, mx, my):
    """``(k, w, ok)``: the call's element ratio ``r = (b mx) / (a my)`` lies between rungs ``k``
    and ``k + 1``, at ``w`` in [0, 1) of the way in log r; ``ok`` False for a ratio that is not
    finite and positive or off the ladder's range (|log r| > 50)."""
    r = (b * mx) / (a * my)
    if not (r > 0.0 and math.isfinite(r)):
        return 0, 0.0, False
    u = math.log(r) / LADDER_DELTA
    if abs(u) * LADDER_DELTA > 50.0:
        return 0, 0.0, False
    k = int(math.floor(u))
    return k, u - k, True


@njit(cache=True)
def stencil_weights(w):
    """Cubic Lagrange weights of rungs k - 1, k, k + 1, k + 2 at ``k + w``."""
    c = np.empty(STENCIL)
    c[0] = -w * (w - 1.0) * (w - 2.0) / 6.0
    c[1] = (w + 1.0) * (w - 1.0) * (w - 2.0) / 2.0
    c[2] = -(w + 1.0) * w * (w - 2.0) / 2.0
    c[3] = (w + 1.0) * w * (w - 1.0) / 6.0
    return c


@njit(cache=True)
def rung_ratio(k):
    """The element ratio of rung ``k``."""
    return math.exp(k * LADDER_DELTA)


@njit(cache=True)
def _recorded(hdr, nu, mx, my):
    """Whether a rung header records a rung (filled or failed) for ``nu`` and this grid."""
    return hdr[4] != 0.0 and hdr[1] == nu and hdr[2] == mx and hdr[3] == my


@njit(cache=True)
def find_rung(L, k, k0, nu, mx, my):
    """``(slot, state)``: the slot holding rung ``k`` for ``nu`` and this grid (``state`` 1, or
    -1 where its NORM failed), else the slot to fill with it (``state`` 0; its header is
    cleared): an empty one, else the one whose rung lies farthest from ``k``, never one holding
    a rung of the stencil ``k0 .. k0 + STENCIL - 1``; slot -1 when none is left (a ladder of
    fewer than ``STENCIL + 1`` slots)."""
    best = -1
    far = -1.0
    for s in range(_nslots(L, mx, my)):
        hdr, Bn, P = rung_views(L, s, mx, my)
        valid = _recorded(hdr, nu, mx, my)
        if valid and hdr[0] == k:
            return s, int(hdr[4])
        if valid and k0 <= hdr[0] < k0 + STENCIL:
            continue
        d = abs(hdr[0] - k) if valid else math.inf
        if d > far:
            far = d
            best = s
    if best >= 0:
        hdr, Bn, P = rung_views(L, best, mx, my)
        hdr[:] = 0.0
    return best, 0


@njit(cache=True)
def mark_rung(L, s, k, nu, mx, my, state=1.0):
    """Record rung ``k`` (for ``nu``, this grid) in slot ``s`` as filled (``state`` 1, its
    spectra not yet) or as failed (-1)."""
    hdr, Bn, P = rung_views(L, s, mx, my)
    hdr[0] = k
    hdr[1] = nu
    hdr[2] = mx
    hdr[3] = my
    hdr[4] = state
    hdr[5:] = 0.0


@njit(cache=True)
def rung_spectra(L, s, mx, my, nbx, nby, Mx, My):
    """Rung slot ``s``'s box spectra for a box of nbx x nby elements embedded in Mx x My
    (complex (3, Mx, My // 2 + 1)), formed from its Bnear when the stored box differs; an empty
    array when they do not fit the rung (not for boxes :func:`_fft_box` picks)."""
    nb, npn, nk = _sizes(mx, my)
    K = My // 2 + 1
    need = 2 * 3 * Mx * K
    if need > nk:
        return np.empty((0, 1, 1), dtype=np.complex128)
    hdr, Bn, P = rung_views(L, s, mx, my)
    o = s * rung_len(mx, my) + _LHDR
    data = L[o:o + need].view(np.complex128).reshape((3, Mx, K))
    if not (hdr[5] == 1.0 and hdr[6] == nbx and hdr[7] == nby and hdr[8] == Mx
            and hdr[9] == My):
        data[:, :, :] = _box_spectra(Bn, mx, my, nbx, nby, Mx, My)
        hdr[5] = 1.0
        hdr[6] = nbx
        hdr[7] = nby
        hdr[8] = Mx
        hdr[9] = My
    return data


@njit(cache=True)
def _nslots(L, mx, my):
    """Rung slots the flat ladder ``L`` holds (:data:`LADDER_SLOTS` at most)."""
    return min(LADDER_SLOTS, L.shape[0] // rung_len(mx, my))


@njit(cache=True)
def _find(L, k, nu, mx, my):
    """The slot holding rung ``k`` for ``nu`` and this grid, or -1."""
    for s in range(_nslots(L, mx, my)):
        hdr, Bn, P = rung_views(L, s, mx, my)
        if _recorded(hdr, nu, mx, my) and hdr[0] == k and hdr[4] == 1.0:
            return s
    return -1


@njit(cache=True)
def extrapolated_pressure(L, k, nu, mx, my, out):
    """NORM's start for rung ``k``: the pressures of the kept rungs next to it on one side (up
    to four consecutive, k - 1, k - 2, ... or k + 1, k + 2, ...; the side with more)
    extrapolated by the polynomial through them, cut at zero, into ``out``. Returns how many
    it used (0: none kept, ``out`` untouched)."""
    best = 0
    side = 1
    for d in (-1, 1):
        n = 0
        while n < 4 and _find(L, k + d * (n + 1), nu, mx, my) >= 0:
            n += 1
        if n > best:
            best = n
            side = d
    if best == 0:
        return 0
    # the polynomial through nodes 1..n evaluated at 0: weight (-1)^(j+1) C(n, j) at node j
    w = np.zeros(4)
    if best == 1:
        w[0] = 1.0
    elif best == 2:
        w[0], w[1] = 2.0, -1.0
    elif best == 3:
        w[0], w[1], w[2] = 3.0, -3.0, 1.0
    else:
        w[0], w[1], w[2], w[3] = 4.0, -6.0, 4.0, -1.0
    out[:, :] = 0.0
    for j in range(best):
        hdr, Bn, P = rung_views(L, _find(L, k + side * (j + 1), nu, mx, my), mx, my)
        for i in range(mx):
            for l in range(my):
                out[i, l] += w[j] * P[i, l]
    for i in range(mx):
        for l in range(my):
            if out[i, l] < 0.0:
                out[i, l] = 0.0
    return best


@njit(cache=True)
def combine_into(out, u0, u1, u2, u3, c):
    """``out = sum_j c[j] u_j`` elementwise (flat views of equal size)."""
    for t in range(out.shape[0]):
        out[t] = c[0] * u0[t] + c[1] * u1[t] + c[2] * u2[t] + c[3] * u3[t]
