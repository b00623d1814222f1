"""Influence coefficients of piecewise-constant tractions on rectangles, two equal elastic half-spaces.

The surface displacement of a half-space under a concentrated surface force is Boussinesq's
solution (normal force) and Cerutti's solution (tangential force), e.g. Johnson, *Contact
Mechanics* (1985), eqs. (3.19)-(3.21) and (3.86); Kalker, *Three-dimensional elastic bodies in
rolling contact* (1990), ch. 5, integrates them over a rectangle of constant traction. At the
surface ``z = 0`` of one body, a unit force at the origin gives, with ``r = sqrt(x^2 + y^2)``::

    u_z = (1 - nu) / (2 pi G) * 1/r                       (normal force)
    u_x = 1 / (2 pi G) * ((1 - nu)/r + nu x^2 / r^3)      (force along x)
    u_y = 1 / (2 pi G) * nu x y / r^3

plus a normal/tangential coupling term proportional to (1 - 2 nu)/G. For two bodies of the same
material loaded by opposite tractions the coupling terms of the two bodies cancel and the
displacement *differences* ``u = u1 - u2`` are twice the expressions above: normal and
tangential problems decouple (eq. 11 of the reference study with ``A_nt = 0``).

Integrating over a rectangle uses the antiderivatives (``d^2 F / dX dY = f``)::

    f = 1/r       :  F = X asinh(Y/|X|) + Y asinh(X/|Y|)
    f = x^2/r^3   :  F = Y asinh(X/|Y|)
    f = y^2/r^3   :  F = X asinh(Y/|X|)
    f = x y/r^3   :  F = -r

evaluated at the four corners of the rectangle relative to the observation point (terms
depending on X alone or Y alone cancel in the corner difference, which is why ``|X|`` may be
used inside the logarithms). These are the closed forms of Kalker (1990, sec. 5.2) and Love
(1929) for a uniformly loaded rectangle; they are checked against numerical quadrature of the
point-force solutions in ``tests/wheelrail/test_exact_influence.py``.

All functions are plain-array numba kernels usable from nopython code.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _xash(X, Y):
    """X * asinh(Y / |X|), continuous with value 0 at X = 0."""
    if X == 0.0:
        return 0.0
    return X * math.asinh(Y / abs(X))


@njit(cache=True)
def _corner(X, Y, nu):
    """Antiderivatives at one corner: (F_zz, F_xx, F_xy, F_yy) without the 1/(pi G) factor."""
    fa = _xash(X, Y)          # X asinh(Y/|X|)
    fb = _xash(Y, X)          # Y asinh(X/|Y|)
    r = math.sqrt(X * X + Y * Y)
    fzz = (1.0 - nu) * (fa + fb)
    fxx = (1.0 - nu) * fa + fb
    fyy = fa + (1.0 - nu) * fb
    fxy = -nu * r
    return fzz, fxx, fxy, fyy


@njit(cache=True)
def rectangle_coefficients(x, y, hx, hy, nu, G):
    """Displacement differences at (x, y) due to unit traction on the rectangle |X|<=hx, |Y|<=hy.

    Returns ``(A_zz, A_xx, A_xy, A_yy)`` in m/Pa for two equal half-spaces (``A_yx = A_xy``).
    """
    x1 = x - hx
    x2 = x + hx
    y1 = y - hy
    y2 = y + hy
    a = _corner(x2, y2, nu)
    b = _corner(x1, y2, nu)
    c = _corner(x2, y1, nu)
    d = _corner(x1, y1, nu)
    f = 1.0 / (math.pi * G)
    return ((a[0] - b[0] - c[0] + d[0]) * f, (a[1] - b[1] - c[1] + d[1]) * f,
            (a[2] - b[2] - c[2] + d[2]) * f, (a[3] - b[3] - c[3] + d[3]) * f)


@njit(cache=True)
def offset_tables(mx, my, dx, dy, nu, G):
    """Coefficients for all element offsets of an mx x my grid of dx x dy rectangles.

    Returns ``A`` of shape (4, 2 mx + 1, 2 my - 1): components (zz, xx, xy, yy) for offsets
    ``k = -mx..mx`` (index ``k + mx``) along x and ``l = -(my-1)..my-1`` (index ``l + my - 1``).
    ``A[c, k + mx, l + my - 1]`` is the displacement at element (i, j) due to unit traction on
    element (i - k, j - l).

    Neighbouring offsets share rectangle corners, so the antiderivatives are evaluated once
    per corner of the offset lattice (a quarter of the evaluations of
    :func:`rectangle_coefficients` per offset) and combined exactly as there; the lattice is
    symmetric about the origin and the antiderivatives odd or even in X and Y, so only its
    quadrant X, Y > 0 is evaluated (another factor 4).
    """
    nk = 2 * mx + 1
    nl = 2 * my - 1
    hx = 0.5 * dx
    hy = 0.5 * dy
    # corner (ic, jc) at x = (ic - mx) dx - hx, y = (jc - (my - 1)) dy - hy
    # The corners lie symmetrically about the origin (corner ic mirrors nk - ic, jc mirrors
    # nl - jc) and the antiderivatives F_zz, F_xx, F_yy are odd in X and in Y, F_xy even in
    # both (asinh is odd): one quadrant is evaluated, the other three are exactly +- its values
    # (a quarter of the asinh).
    Fc = np.empty((4, nk + 1, nl + 1))
    for ic in range(mx + 1, nk + 1):
        X = (ic - mx) * dx - hx
        ir = nk - ic
        for jc in range(my, nl + 1):
            Y = (jc - (my - 1)) * dy - hy
            jr = nl - jc
            fzz, fxx, fxy, fyy = _corner(X, Y, nu)
            Fc[0, ic, jc] = fzz
            Fc[1, ic, jc] = fxx
            Fc[2, ic, jc] = fxy
            Fc[3, ic, jc] = fyy
            Fc[0, ir, jc] = -fzz
            Fc[1, ir, jc] = -fxx
            Fc[2, ir, jc] = fxy
            Fc[3, ir, jc] = -fyy
            Fc[0, ic, jr] = -fzz
            Fc[1, ic, jr] = -fxx
            Fc[2, ic, jr] = fxy
            Fc[3, ic, jr] = -fyy
            Fc[0, ir, jr] = fzz
            Fc[1, ir, jr] = fxx
            Fc[2, ir, jr] = fxy
            Fc[3, ir, jr] = fyy
    A = np.empty((4, nk, nl))
    f = 1.0 / (math.pi * G)
    for c in range(4):
        for ik in range(nk):
            for il in range(nl):
                # corners x + hx / x - hx (ik + 1 / ik), y + hy / y - hy (il + 1 / il)
                A[c, ik, il] = (Fc[c, ik + 1, il + 1] - Fc[c, ik, il + 1] - Fc[c, ik + 1, il]
                                + Fc[c, ik, il]) * f
    return A
