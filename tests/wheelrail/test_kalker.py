"""Kalker's linear theory: coefficients against Kalker's Table E.3 and the known asymptotes."""
import math

import numpy as np
import pytest

from wheelrail import creep_forces, kalker
from wheelrail._kalker_table import G_ROWS, NU_COLS, TABLE_A_LT_B, TABLE_B_LT_A


@pytest.mark.parametrize("n,nu", list(enumerate(NU_COLS)))
def test_coefficients_at_table_points(n, nu):
    # Kalker 1990, Table E.3: the interpolation passes through every printed value
    for i, g in enumerate(G_ROWS):
        got = kalker.coefficients(g, nu)
        assert got == pytest.approx(TABLE_A_LT_B[i, :, n], rel=1e-12)
        got = kalker.coefficients(1 / g, nu)
        assert got == pytest.approx(TABLE_B_LT_A[i, :, n], rel=1e-12)


def test_nu_zero_gives_c11_equal_c22():
    # For nu = 0 the longitudinal and lateral problems coincide (Kalker 1990, App. E): C11 = C22
    for g in np.geomspace(0.05, 20, 41):
        c11, c22, _, _ = kalker.coefficients(g, 0.0)
        assert c11 == pytest.approx(c22, rel=1e-9)


def test_asymptotes_far_outside_table():
    # a/b -> 0: C11 -> pi^2/(4(1-nu)), C22 -> pi^2/4 (Kalker 1990, App. E)
    nu = 0.28
    c11, c22, c23, c33 = kalker.coefficients(1e-3, nu)
    assert c11 == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=1e-3)
    assert c22 == pytest.approx(math.pi ** 2 / 4, rel=1e-3)
    # thin-strip limit of the spin moment: C33 -> pi^2 / (16 (1 - nu) g)
    assert c33 * 1e-3 == pytest.approx(math.pi ** 2 / (16 * (1 - nu)), rel=1e-3)


@pytest.mark.parametrize("c", range(4))
def test_smooth_and_continuous_over_range(c):
    nu = 0.28
    g = np.geomspace(0.05, 20, 801)
    v = np.array([kalker.coefficients(x, nu)[c] for x in g])
    assert np.all(np.isfinite(v)) and np.all(v > 0)
    # no jump: neighbouring values (0.8 % apart in a/b) differ by < 2 %
    assert np.max(np.abs(np.diff(np.log(v)))) < 0.02


def test_linear_forces_eq5_signs():
    a, b, E, nu = 0.006, 0.004, 2.1e11, 0.28
    G = E / (2 * (1 + nu))
    c11, c22, c23, c33 = kalker.coefficients(a / b, nu)
    fx, fy, mz = kalker.linear_forces(a, b, 1e-3, 0, 0, E=E, nu=nu)
    assert fx == pytest.approx(-G * a * b * c11 * 1e-3) and fy == 0 and mz == 0
    fx, fy, mz = kalker.linear_forces(a, b, 0, 0, 0.5, E=E, nu=nu)
    assert fy == pytest.approx(-G * (a * b) ** 1.5 * c23 * 0.5)
    assert mz == pytest.approx(-G * (a * b) ** 2 * c33 * 0.5)
    fx, fy, mz = kalker.linear_forces(a, b, 0, 2e-3, 0, E=E, nu=nu)
    assert mz == pytest.approx(+G * (a * b) ** 1.5 * c23 * 2e-3)   # C32 = -C23
    r = creep_forces(a, b, 1e4, 0, 2e-3, 0, mu=0.3, method="linear")
    assert (r.fx, r.fy, r.mz) == pytest.approx((fx, fy, mz))


@pytest.mark.parametrize("bad,match", [(0.0, "a_over_b"), (-1.0, "a_over_b"), (1e4, "a_over_b")])
def test_bad_ratio(bad, match):
    with pytest.raises(ValueError, match=match):
        kalker.coefficients(bad, 0.28)


def test_bad_nu():
    with pytest.raises(ValueError, match="nu"):
        kalker.coefficients(1.0, 0.51)


def test_c33_is_interpolated_in_c_not_in_its_inverse():
    # C33 between the tabulated nu = 0, 0.25, 0.5 is the quadratic through C itself (C11, C22,
    # C23 through 1/C, as CONTACT's linrol): where b/a is small C33 falls 3.5-fold over nu and
    # the exact solver, grid-converged at the tabulated nu and at 0.28, sides with the C rule
    # (docs/validation/exact.md: the 1/C rule is 3.8 % below it at a/b = 10). Here the rule
    # itself, at b/a = 0.1 (Table E.3 row: 0.795, 0.526, 0.228), computed independently.
    nu = 0.28
    c = (0.795, 0.526, 0.228)
    l0 = (nu - 0.25) * (nu - 0.5) / (0.25 * 0.5)
    l1 = nu * (nu - 0.5) / (0.25 * -0.25)
    l2 = nu * (nu - 0.25) / (0.5 * 0.25)
    want = l0 * c[0] + l1 * c[1] + l2 * c[2]
    assert kalker.coefficients(10.0, nu)[3] == pytest.approx(want, rel=1e-9)
    inverse = 1.0 / (l0 / c[0] + l1 / c[1] + l2 / c[2])
    assert abs(want / inverse - 1.0) > 0.03          # the two rules are far apart here


def test_table_entries_against_an_independent_copy():
    # The test above checks the interpolation against our own table; this pins table values to
    # an independent copy of Kalker 1990 Table E.3: CONTACT (eve70a/CONTACT, src/m_hertz.f90,
    # routine linrol, data cij; C11, C22, C23, no C33), rows a/b = 0.1, 0.5, 1 and b/a = 0.1,
    # 0.5, columns nu = 0, 0.25, 0.5. (All 60 C11-C23 entries agreed when this was written.)
    contact = {  # (case, g): ((C11 x3), (C22 x3), (C23 x3))
        ("a<b", 0.1): ((2.51, 3.31, 4.85), (2.51, 2.52, 2.53), (0.334, 0.473, 0.731)),
        ("a<b", 0.5): ((2.88, 3.62, 4.83), (2.88, 3.01, 3.14), (0.827, 0.929, 1.07)),
        ("a<b", 1.0): ((3.40, 4.12, 5.20), (3.40, 3.67, 3.98), (1.33, 1.47, 1.63)),
        ("a>b", 0.1): ((10.7, 11.7, 12.9), (10.7, 12.8, 16.0), (12.2, 14.6, 18.0)),
        ("a>b", 0.5): ((4.37, 5.10, 6.11), (4.37, 4.90, 5.56), (2.35, 2.62, 2.96)),
    }
    for (case, g), coefs in contact.items():
        tab = TABLE_A_LT_B if case == "a<b" else TABLE_B_LT_A
        i = int(np.argmin(np.abs(G_ROWS - g)))
        assert G_ROWS[i] == pytest.approx(g)
        for c, row in enumerate(coefs):
            assert tuple(tab[i, c, :]) == pytest.approx(row, abs=1e-12), (case, g, c)


def test_cij3_is_cij_without_c33():
    # cij3 shares the logarithm and the spline interval between C11, C22, C23: the same
    # formulas, so coefficient()'s values to rounding (the compiler may order the operations
    # differently), inside and outside the table
    from wheelrail import _kalker_kernels as kk
    for g in np.exp(np.linspace(np.log(0.01), np.log(100.0), 997)):
        for nu in (0.0, 0.28, 0.5):
            ref = tuple(kk.coefficient(g, nu, c) for c in range(4))
            assert kk.cij3(g, nu) == pytest.approx(ref[:3], rel=1e-15, abs=0)
            assert kk.cij(g, nu) == pytest.approx(ref, rel=1e-15, abs=0)
