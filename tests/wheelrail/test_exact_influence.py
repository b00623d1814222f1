"""Rectangle-integrated Boussinesq/Cerutti coefficients against quadrature of the point solutions.

Reference: the point-force surface displacements of a half-space (Johnson, Contact Mechanics,
1985, eqs. 3.19-3.21 Boussinesq, 3.86 Cerutti at z = 0), integrated numerically here; two equal
bodies double them (docs: wheelrail/exact/influence.py).
"""
import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from wheelrail.exact.influence import offset_tables, rectangle_coefficients

NU, G = 0.28, 8.2e10


def _quad(f, x, y, hx, hy):
    return dblquad(lambda Y, X: f(X, Y), x - hx, x + hx, y - hy, y + hy, epsabs=1e-14,
                   epsrel=1e-11)[0]


@pytest.mark.parametrize("x, y, hx, hy", [(1.7, -0.9, 0.5, 0.3), (-2.0, 0.4, 0.25, 1.0),
                                          (0.0, 3.0, 0.5, 0.5)])
def test_rectangle_matches_quadrature(x, y, hx, hy):
    r = lambda X, Y: math.hypot(X, Y)
    c = 1.0 / (math.pi * G)
    ref = (c * (1 - NU) * _quad(lambda X, Y: 1 / r(X, Y), x, y, hx, hy),
           c * _quad(lambda X, Y: (1 - NU) / r(X, Y) + NU * X * X / r(X, Y) ** 3, x, y, hx, hy),
           c * _quad(lambda X, Y: NU * X * Y / r(X, Y) ** 3, x, y, hx, hy),
           c * _quad(lambda X, Y: (1 - NU) / r(X, Y) + NU * Y * Y / r(X, Y) ** 3, x, y, hx, hy))
    got = rectangle_coefficients(x, y, hx, hy, NU, G)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9 * abs(ref[0]))


def test_self_coefficient_closed_form():
    # Square element, observation at its centre: int int 1/r over [-h,h]^2 = 8 h asinh(1)
    # (elementary); A_zz = (1-nu)/(pi G) times that.
    h = 0.5
    zz, xx, xy, yy = rectangle_coefficients(0.0, 0.0, h, h, NU, G)
    assert zz == pytest.approx((1 - NU) / (math.pi * G) * 8 * h * math.asinh(1.0), rel=1e-13)
    assert xy == 0.0
    assert xx == pytest.approx(yy, rel=1e-13)


def test_tables_symmetry():
    A = offset_tables(6, 5, 1.0, 0.7, NU, G)
    mx, my = 6, 5
    # zz, xx, yy even in both offsets; xy odd in each
    for c in (0, 1, 3):
        np.testing.assert_allclose(A[c], A[c][::-1], rtol=1e-12)
        np.testing.assert_allclose(A[c], A[c][:, ::-1], rtol=1e-12)
    np.testing.assert_allclose(A[2], -A[2][::-1], atol=1e-25)
    np.testing.assert_allclose(A[2], -A[2][:, ::-1], atol=1e-25)
    np.testing.assert_allclose(A[2, :, my - 1], 0.0, atol=1e-14 * abs(A[0]).max())
    assert A.shape == (4, 2 * mx + 1, 2 * my - 1)


def test_offset_tables_equal_the_per_rectangle_closed_form():
    """``offset_tables`` evaluates one quadrant of its corner lattice and mirrors it; every
    entry must equal :func:`rectangle_coefficients` (the four corners of that offset's
    rectangle evaluated directly), on a grid with mx != my and elements that are not square."""
    mx, my, dx, dy = 5, 7, 1.3e-3, 0.9e-3
    A = offset_tables(mx, my, dx, dy, NU, G)
    scale = np.abs(A).max(axis=(1, 2))
    for k in range(-mx, mx + 1):
        for l in range(-(my - 1), my):
            ref = rectangle_coefficients(k * dx, l * dy, 0.5 * dx, 0.5 * dy, NU, G)
            for c in range(4):
                assert abs(A[c, k + mx, l + my - 1] - ref[c]) <= 1e-12 * scale[c], (c, k, l)
