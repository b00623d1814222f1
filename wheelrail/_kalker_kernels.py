"""Numba kernels of Kalker's linear theory: creepage coefficients C_ij(a/b, nu) and eq. 5.

Interpolation inside Kalker's Table E.3 (``_kalker_table``): a cubic spline of ln C against
ln(a/b) through the table points for each tabulated nu (0, 0.25, 0.5), then quadratic
interpolation in nu: of 1/C for C11, C22, C23 (1/C11 is close to linear in nu, cf. the asymptote
C11 -> pi^2 / (4 (1 - nu)); CONTACT's ``linrol`` does the same), of C itself for C33. C33 falls
~3.5-fold from nu = 0 to 0.5 where b/a is small (0.795, 0.526, 0.228 at b/a = 0.1), so 1/C is
strongly curved in nu there; the 1/C rule puts C33(nu = 0.28) 3.4 % (b/a = 0.1) and 1.3 %
(b/a = 0.2) below the C rule. Our exact solver decides it (docs/validation/exact.md):
grid-converged at the tabulated nu = 0 and 0.25 it is +0.3 ... +0.5 % above the table's C33 at
a/b = 5 and 10, and at nu = 0.28 +0.3 / +0.4 % above the C rule, while the 1/C rule is 1.6 /
3.8 % below the solver. For C11, C22, C23 the two rules differ by 0.42 % at most at nu = 0.28
(1.5 % elsewhere in 0-0.5). Outside 0.1 <= a/b <= 10 Kalker's asymptotes are used, blended so
that they meet the table at its edge (the blend's weight falls linearly to 0 as a/b -> 0 or
b/a -> 0):

- a/b -> 0 (Kalker 1990, App. E; also CONTACT m_hertz ``linrol``): C11 = pi^2/(4(1-nu)),
  C22 = pi^2/4, C23 = pi sqrt(g)/(3(1-nu)) (1 + nu (ln(16/g) - 5)); C33 = pi^2/(16 (1-nu) g)
  (thin strips: each strip y is a 2-D Carter strip of half-length a(y) whose longitudinal
  creepage is -phi*y; integrating its moment gives this value).
- b/a -> 0, L = ln(16/g^2), g = b/a: C11 = 2pi/((L-2nu) g) (1 + (3-ln4)/(L-2nu)),
  C22 = 2pi/g (1 + (1-nu)(3-ln4)/((1-nu)L+2nu)) / ((1-nu)L+2nu),
  C23 = 2pi / (3 g^1.5 ((1-nu)L - 2 + 4nu)); C33: power-law continuation of the last two
  table points (no closed asymptote is used).
"""
import math

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline

from ._kalker_table import G_ROWS, NU_COLS, TABLE_A_LT_B, TABLE_B_LT_A


def _build_spline():
    ab = np.concatenate([G_ROWS, 1.0 / G_ROWS[::-1][1:]])            # 0.1 ... 1 ... 10
    vals = np.concatenate([TABLE_A_LT_B, TABLE_B_LT_A[::-1][1:]])    # (19, 4, 3)
    t = np.log(ab)
    coef = np.empty((3, 4, 4, t.size - 1))                           # nu, coef-index, power, interval
    for n in range(3):
        for c in range(4):
            cs = CubicSpline(t, np.log(vals[:, c, n]), bc_type="not-a-knot")
            coef[n, c] = cs.c
    return t, coef, vals


KNOTS, SPLINE_COEF, TABLE_ALL = _build_spline()
T_MIN = float(KNOTS[0])
T_MAX = float(KNOTS[-1])


@njit(cache=True)
def _interval(t):
    """Index k of the spline interval [KNOTS[k], KNOTS[k+1]] that holds t (clamped)."""
    k = KNOTS.size - 2
    for i in range(KNOTS.size - 1):
        if t <= KNOTS[i + 1]:
            k = i
            break
    return k


@njit(cache=True, inline="always")
def _spline_at(d, k, n, c):
    """exp of the spline of ln C_c, tabulated nu number n, at t = KNOTS[k] + d."""
    s = SPLINE_COEF[n, c, 0, k]
    for p in range(1, 4):
        s = s * d + SPLINE_COEF[n, c, p, k]
    return math.exp(s)


@njit(cache=True)
def _table_at(t, n, c):
    """Spline value C_c(t = ln a/b) for the n-th tabulated nu."""
    k = _interval(t)
    return _spline_at(t - KNOTS[k], k, n, c)


@njit(cache=True)
def _nu_interp(c0, c1, c2, nu, inverse):
    """Quadratic Lagrange interpolation through nu = 0, 0.25, 0.5: of 1/C (``inverse``) or of C."""
    l0 = (nu - 0.25) * (nu - 0.5) / ((0.0 - 0.25) * (0.0 - 0.5))
    l1 = (nu - 0.0) * (nu - 0.5) / ((0.25 - 0.0) * (0.25 - 0.5))
    l2 = (nu - 0.0) * (nu - 0.25) / ((0.5 - 0.0) * (0.5 - 0.25))
    if inverse:
        return 1.0 / (l0 / c0 + l1 / c1 + l2 / c2)
    return l0 * c0 + l1 * c1 + l2 * c2


@njit(cache=True)
def _table(t, nu, c):
    # C11, C22, C23: 1/C (as CONTACT's linrol); C33: C itself, see the module docstring
    return _nu_interp(_table_at(t, 0, c), _table_at(t, 1, c), _table_at(t, 2, c), nu, c != 3)


@njit(cache=True)
def _asym_small(g, nu, c):
    """Asymptotes for g = a/b -> 0."""
    if c == 0:
        return math.pi ** 2 / (4.0 * (1.0 - nu))
    if c == 1:
        return math.pi ** 2 / 4.0
    if c == 2:
        return math.pi * math.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    return math.pi ** 2 / (16.0 * (1.0 - nu) * g)


@njit(cache=True)
def _asym_large(g, nu, c):
    """Asymptotes for g = b/a -> 0 (C33 excluded: power-law continuation instead)."""
    lam = math.log(16.0 / (g * g))
    l4 = 3.0 - math.log(4.0)
    if c == 0:
        return 2.0 * math.pi / ((lam - 2.0 * nu) * g) * (1.0 + l4 / (lam - 2.0 * nu))
    if c == 1:
        den = (1.0 - nu) * lam + 2.0 * nu
        return 2.0 * math.pi / g * (1.0 + (1.0 - nu) * l4 / den) / den
    return 2.0 * math.pi / (3.0 * g ** 1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))


@njit(cache=True)
def coefficient(a_over_b, nu, c):
    """Kalker's C_c (c = 0: C11, 1: C22, 2: C23, 3: C33) at a/b and nu."""
    t = math.log(a_over_b)
    if t < T_MIN:
        g = a_over_b
        g0 = 0.1
        r = _table(T_MIN, nu, c) / _asym_small(g0, nu, c)
        return _asym_small(g, nu, c) * (1.0 + (r - 1.0) * g / g0)
    if t > T_MAX:
        g = 1.0 / a_over_b
        g0 = 0.1
        if c == 3:
            # power law through the last two table points (b/a = 0.2, 0.1)
            c1 = _table(T_MAX, nu, c)
            c2 = _table(math.log(5.0), nu, c)
            slope = (math.log(c1) - math.log(c2)) / (math.log(g0) - math.log(0.2))
            return c1 * (g / g0) ** slope
        r = _table(T_MAX, nu, c) / _asym_large(g0, nu, c)
        return _asym_large(g, nu, c) * (1.0 + (r - 1.0) * g / g0)
    return _table(t, nu, c)


@njit(cache=True)
def cij(a_over_b, nu):
    """(C11, C22, C23, C33) of Kalker's linear theory at a/b and Poisson's ratio nu."""
    c11, c22, c23 = cij3(a_over_b, nu)
    return c11, c22, c23, coefficient(a_over_b, nu, 3)


@njit(cache=True)
def cij3(a_over_b, nu):
    """(C11, C22, C23) at a/b and nu: :func:`coefficient`'s formulas, with the logarithm and
    the spline interval found once for the three inside the table (FASTSIM's flexibilities
    need no C33)."""
    t = math.log(a_over_b)
    if t < T_MIN or t > T_MAX:
        return (coefficient(a_over_b, nu, 0), coefficient(a_over_b, nu, 1),
                coefficient(a_over_b, nu, 2))
    k = _interval(t)
    d = t - KNOTS[k]
    return (_nu_interp(_spline_at(d, k, 0, 0), _spline_at(d, k, 1, 0), _spline_at(d, k, 2, 0), nu, True),
            _nu_interp(_spline_at(d, k, 0, 1), _spline_at(d, k, 1, 1), _spline_at(d, k, 2, 1), nu, True),
            _nu_interp(_spline_at(d, k, 0, 2), _spline_at(d, k, 1, 2), _spline_at(d, k, 2, 2), nu, True))


@njit(cache=True)
def linear_totals(a, b, xi, eta, phi, G, nu):
    """Kalker's linear theory, eq. 5 of the reference study: (fx, fy, mz), rail on wheel."""
    c11, c22, c23, c33 = cij(a / b, nu)
    ab = a * b
    sab = math.sqrt(ab)
    fx = -G * ab * c11 * xi
    fy = -G * ab * c22 * eta - G * ab * sab * c23 * phi
    mz = G * ab * sab * c23 * eta - G * ab * ab * c33 * phi
    return fx, fy, mz
