"""Tabulated exact theory (wheelrail.exact_table, method "exact-table") and the exact solver's
``extrapolate`` option.

References: the exact solver itself (wheelrail.exact: table nodes recomputed, symmetries,
similarity, the accuracy study), Kalker's linear theory computed by wheelrail.linear_theory
(small-creepage limit), full sliding by quadrature (large-creepage limit).
"""
import math

import numpy as np
import pytest

import wheelrail
from wheelrail import kernels
from wheelrail.exact import ExactSolver
from wheelrail.exact.solver import richardson
from wheelrail.exact_table import ExactTable, load
from wheelrail.exact_table import build as B
from wheelrail.exact_table import spline
from wheelrail.exact_table._kernels import exact_table_totals
from wheelrail.linear_theory import creepage_coefficients

NU = 0.28
E = 2.1e11
G = E / (2 * (1 + NU))


@pytest.fixture(scope="module")
def tab():
    return load()


@pytest.fixture(scope="module")
def solver():
    return ExactSolver(E=E, nu=NU)


def norm(f, a, b, fn, mu):
    return np.array(f) / np.array([mu * fn, mu * fn, mu * fn * math.sqrt(a * b)])


def creepages(tab, ab, d, r, sab=5e-3, fn=60e3, mu=0.3):
    """Physical (a, b, xi, eta, phi) of scaled direction d and magnitude r at a/b = ab, with
    the table's own creepage coefficients (C11, C22, C_phi = hypot(C23, C33); at nodes
    exactly, between them interpolated)."""
    a, b = sab * math.sqrt(ab), sab / math.sqrt(ab)
    C = np.column_stack([tab.C[:, 0], tab.C[:, 1], np.hypot(tab.C[:, 2], tab.C[:, 3])])
    c = [np.interp(math.log(ab), np.log(tab.ab), C[:, i]) for i in range(3)]
    if np.any(np.isclose(tab.ab, ab, rtol=1e-12)):
        c = C[np.argmin(abs(tab.ab - ab))]
    k = G * a * b / (3 * mu * fn)
    return a, b, r * d[0] / (c[0] * k), r * d[1] / (c[1] * k), r * d[2] / (c[2] * k * sab)


# -- the exact solver's symmetries and the extrapolate option --------------------------------
@pytest.mark.parametrize("xi,eta,phi", [(1e-3, -7e-4, 0.5), (3e-4, 1e-3, -2.0)])
def test_symmetries_of_steady_rolling_on_a_hertzian_ellipse(solver, xi, eta, phi):
    """The table's folds: (xi, -eta, -phi) -> (Fx, -Fy, -Mz) (reflection y -> -y) and
    (-xi, eta, phi) -> (-Fx, Fy, Mz) (with the full reversal), on the solver's grid."""
    a, b, fn, mu = 8e-3, 3e-3, 60e3, 0.3
    f = [solver.solve_hertz(a, b, fn, sx * xi, sy * eta, sy * phi, mu=mu, grid=(16, 16),
                            tol=1e-10) for sx, sy in ((1, 1), (1, -1), (-1, 1))]
    F = np.array([(r.fx, r.fy, r.mz) for r in f]) / (mu * fn)
    np.testing.assert_allclose(F[1], F[0] * (1, -1, -1), atol=1e-8)
    np.testing.assert_allclose(F[2], F[0] * (-1, 1, 1), atol=1e-8)


def test_extrapolate_is_richardson_of_the_two_grids(solver):
    a, b, fn = 6e-3, 4e-3, 50e3
    r = solver.solve_hertz(a, b, fn, 1e-3, 5e-4, 0.3, mu=0.3, grid=(10, 10), extrapolate=True)
    c = solver.solve_hertz(a, b, fn, 1e-3, 5e-4, 0.3, mu=0.3, grid=(10, 10), margin=0.2)
    f = solver.solve_hertz(a, b, fn, 1e-3, 5e-4, 0.3, mu=0.3, grid=(20, 20), margin=0.2)
    assert (r.grid.mx, r.grid.my) == (20, 20) and r.extra["extrapolated"]
    np.testing.assert_allclose((r.fx, r.fy, r.mz), (2 * f.fx - c.fx, 2 * f.fy - c.fy,
                                                    2 * f.mz - c.mz), rtol=1e-6, atol=1e-6)
    assert richardson((1.0,), (3.0,), order=2) == (pytest.approx(3.0 + 2.0 / 3.0),)
    # warm start of both grids from an extrapolated result: same answer
    w = solver.solve_hertz(a, b, fn, 1.01e-3, 5e-4, 0.3, mu=0.3, grid=(10, 10),
                           extrapolate=True, init=r)
    n = solver.solve_hertz(a, b, fn, 1.01e-3, 5e-4, 0.3, mu=0.3, grid=(10, 10),
                           extrapolate=True)
    np.testing.assert_allclose((w.fx, w.fy, w.mz), (n.fx, n.fy, n.mz), rtol=1e-5)


def test_creep_forces_exact_takes_extrapolate():
    kw = dict(mu=0.3, method="exact", grid=(10, 10))
    r = wheelrail.creep_forces(6e-3, 4e-3, 50e3, 1e-3, 0.0, 0.0, extrapolate=True, **kw)
    f = wheelrail.creep_forces(6e-3, 4e-3, 50e3, 1e-3, 0.0, 0.0, grid=(20, 20), mu=0.3,
                               method="exact", margin=0.2)
    assert r.px.shape == (20, 20)
    assert abs(r.fx - f.fx) < 0.02 * 0.3 * 50e3 and r.fx != f.fx


# -- the table against the exact solver ----------------------------------------------------
def test_shipped_table_grid(tab):
    """The shipped table: nu = 0.28, a/b 0.05-20, all node values finite, no solve above its
    tolerance."""
    assert tab.nu == NU and tab.ab_range == pytest.approx((0.05, 20.0))
    assert tab.shape == (25, 29, 17, 51)
    g = B.DEFAULT_GRID                  # the shipped table is the defaults' build
    assert (g["nt"], g["nth"], g["nbe"], g["pole_split"], g["nab"]) == (29, 17, 49, 1, 25)
    np.testing.assert_array_equal(tab.beta, B.beta_nodes(g["nbe"], g["pole_split"]))
    assert list(tab.mesh) == list(B.node_meshes(tab.ab, g["mesh"], g["fine_below"], g["fine_mesh"]))
    assert tab.info["missed"] == 0


def test_table_nodes_recomputed_with_the_solver(tab, solver):
    """A sample of interior nodes (seeded) solved again, cold, as the build does (extrapolated
    from the table's grids, its force stopping test): the stored values to 3e-5 mu fn (both
    solves stop on a force step of 1e-5 mu fn; the build's warm ramp and this cold solve stop
    at different iterates), and the spline passes through them (to 1e-5: on the folds the
    spline holds the node values averaged over the symmetries)."""
    rng = np.random.default_rng(7)
    dirs = B.directions(tab.shape[2], tab.beta)
    nt = tab.shape[1]
    worst = worst_spline = 0.0
    for _ in range(10):
        iab = int(rng.integers(tab.shape[0]))
        it = int(rng.integers(1, nt - 1))
        ith, ibe, d = dirs[int(rng.integers(len(dirs)))]
        t = it / (nt - 1)
        ab = float(tab.ab[iab])
        a, b, xi, eta, phi = creepages(tab, ab, d, t / (1 - t), sab=B.SQRT_AB, fn=B.FN,
                                       mu=B.MU)
        r = solver.solve_hertz(a, b, B.FN, xi, eta, phi, mu=B.MU, grid=(int(tab.mesh[iab]),) * 2,
                               extrapolate=True, maxit=5000, ftol=B.FTOL)
        f = norm((r.fx, r.fy, r.mz), a, b, B.FN, B.MU)
        worst = max(worst, np.abs(f - t * tab.Q[iab, it, ith, ibe]).max())
        ft = norm(tab.totals(a, b, B.FN, xi, eta, phi, B.MU, G, NU), a, b, B.FN, B.MU)
        worst_spline = max(worst_spline, np.abs(ft - t * tab.Q[iab, it, ith, ibe]).max())
    assert worst < 3e-5
    assert worst_spline < 1e-5


def test_build_solves_the_elongated_nodes_on_the_fine_mesh():
    """A small build: the nodes at a/b below ``fine_below`` hold the ramps of ``fine_mesh``
    (their n/2n extrapolation), the others those of ``mesh``, and the table records which."""
    kw = dict(nt=4, nth=3, nbe=5, pole_split=1)
    arr = B.build(NU, nab=4, ab_range=(0.1, 2.0), mesh=6, fine_below=0.3, fine_mesh=8,
                  progress=None, **kw)
    assert list(arr["mesh"]) == [8, 8, 6, 6]
    assert list(ExactTable(arr).mesh) == [8, 8, 6, 6]
    for iab, m in ((0, 8), (3, 6)):
        q = B.ab_nodes(float(arr["ab"][iab]), NU, mesh=m, **kw)["Q"].astype(np.float32)
        np.testing.assert_array_equal(arr["Q"][iab], q)
    other = B.ab_nodes(float(arr["ab"][0]), NU, mesh=6, **kw)["Q"].astype(np.float32)
    assert np.abs(arr["Q"][0] - other).max() > 1e-4


def test_similarity_size_load_friction_modulus(tab, solver):
    """Normalised forces depend on a/b, nu and the scaled creepages only: the same scaled
    case at another size, load, friction and modulus gives the same values, from the solver
    (which the table's similarity rests on) and from the table."""
    out_s, out_t = [], []
    for sab, fn, mu, e in ((5e-3, 60e3, 0.3, E), (3e-3, 20e3, 0.45, 1.2e11)):
        g = e / (2 * (1 + NU))
        a, b = sab * 1.5, sab / 1.5
        c = creepage_coefficients(2.25, NU)
        k = g * a * b / (3 * mu * fn)
        xi, eta, phi = 0.4 / (c.c11 * k), 0.3 / (c.c22 * k), -0.5 / (c.c23 * k * sab)
        s = ExactSolver(E=e, nu=NU)
        r = s.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(16, 16), tol=1e-10)
        out_s.append(norm((r.fx, r.fy, r.mz), a, b, fn, mu))
        out_t.append(norm(tab.totals(a, b, fn, xi, eta, phi, mu, g, NU), a, b, fn, mu))
    np.testing.assert_allclose(out_s[0], out_s[1], atol=1e-8)
    # the table's scaling uses its spline of the coefficients: agreement to that spline
    np.testing.assert_allclose(out_t[0], out_t[1], atol=1e-4)


def test_small_creepage_limit_is_the_linear_theory(tab):
    """Vanishing creepage (r = 1e-6 in scaled units) at a/b on and between nodes, several
    directions: the table's forces are Kalker's linear theory (coefficients computed by
    wheelrail.linear_theory) within 0.5 % (of the largest linear component)."""
    rng = np.random.default_rng(3)
    fn, mu, sab = 60e3, 0.3, 5e-3
    for ab in (0.05, 0.137, 1.0, 3.3, 20.0):
        c = creepage_coefficients(ab, NU)
        a, b = sab * math.sqrt(ab), sab / math.sqrt(ab)
        for _ in range(4):
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            k = G * a * b / (3 * mu * fn) * 1e6
            xi, eta, phi = d[0] / (c.c11 * k), d[1] / (c.c22 * k), d[2] / (c.c23 * k * sab)
            lin = np.array([-G * a * b * c.c11 * xi,
                            -G * a * b * (c.c22 * eta + sab * c.c23 * phi),
                            G * (a * b) ** 1.5 * (c.c23 * eta - sab * c.c33 * phi)])
            f = np.array(tab.totals(a, b, fn, xi, eta, phi, mu, G, NU))
            scale = np.abs(lin / np.array([1, 1, sab])).max()
            assert np.abs((f - lin) / np.array([1, 1, sab])).max() < 0.005 * scale, (ab, d)


def test_small_creepage_between_the_linear_row_and_the_solved_rows(tab, solver):
    """Between the analytic t = 0 row and the first solved row (t = 1/14, r = 0.077) the table
    stays within 0.005 mu fn of the extrapolated solver (half the accuracy target; the 20/40
    extrapolated solves themselves differ from the linear theory by 0.6-3 % of the force at
    r = 1e-3: docs/validation/exact_table.md), at r = 0.005, 0.02 and 0.05."""
    for ab, d in ((0.5, (0.6, 0.0, 0.8)), (4.0, (0.0, 0.8, -0.6)), (1.0, (0.8, 0.6, 0.0))):
        for r in (0.005, 0.02, 0.05):
            a, b, xi, eta, phi = creepages(tab, ab, d, r)
            res = solver.solve_hertz(a, b, 60e3, xi, eta, phi, mu=0.3, grid=(20, 20),
                                     extrapolate=True)
            fs = norm((res.fx, res.fy, res.mz), a, b, 60e3, 0.3)
            ft = norm(tab.totals(a, b, 60e3, xi, eta, phi, 0.3, G, NU), a, b, 60e3, 0.3)
            assert np.abs(fs - ft).max() < 0.005, (ab, d, r, fs, ft)


def test_full_sliding_limit(tab, solver):
    """Huge creepage: the table's forces are full sliding (quadrature, the t = 1 row), and
    the quadrature agrees with the solver at a large creepage (r = 1e4) on 40 x 40 and 80 x 80
    to 2e-3 mu fn (without the spin term's upstream offset, a first-order term of its own; the
    staircase of the discrete contact edge makes the error non-monotone in the grid: measured
    1.2e-3 / 1.3e-3 and 0.9e-3 / 1.6e-3 on 40 x 40 / 80 x 80 for the two cases here;
    the same noise makes 20/40 extrapolations err by up to 9e-3 in full sliding with spin)."""
    for ab, d in ((0.3, (0.3, 0.4, math.sqrt(0.75))), (2.0, (0.0, 0.6, -0.8))):
        c = creepage_coefficients(ab, NU)
        q = B.full_sliding(ab, np.array(d), (c.c11, c.c22, c.c23, c.c33))
        a, b, xi, eta, phi = creepages(tab, ab, d, 1e4)
        e = [np.abs(norm((r.fx, r.fy, r.mz), a, b, 60e3, 0.3) - q).max() for r in
             (solver.solve_hertz(a, b, 60e3, xi, eta, phi, mu=0.3, grid=(m, m),
                                 spin_shift=0.0) for m in (40, 80))]
        assert max(e) < 2e-3, e
        a, b, xi, eta, phi = creepages(tab, ab, d, 1e9)
        ft = norm(tab.totals(a, b, 60e3, xi, eta, phi, 0.3, G, NU), a, b, 60e3, 0.3)
        # a/b and direction between nodes: the t = 1 row's interpolation (measured 1.9e-4 and
        # 1.2e-3; full sliding has a weak singularity where the spin pole crosses the edge)
        assert np.abs(ft - q).max() < 2e-3


def test_full_sliding_fy_bends_within_a_beta_step_near_pure_spin_at_small_ab():
    """Where a uniform direction grid is too coarse: near pure spin at a/b ~ 0.05 the spin pole
    lies inside the short patch and leaves it within a few degrees of direction, so in full
    sliding Fy's slope in beta falls within one beta step (pi/48) of the pole: over the first
    quarter step it is 2.7 times that over the step after the next at a/b = 0.05 (1.6 at 0.1),
    and equal within 1 % from a/b = 0.3 up. Hence the split step next to each pole (next test;
    docs/validation/exact_table.md, "Accuracy")."""
    step = math.pi / 48
    be = 0.5 * math.pi - np.array([0.0, step / 4, step, 2 * step])
    th = math.radians(85.8)
    d = np.stack([np.cos(be) * math.cos(th), np.cos(be) * math.sin(th), np.sin(be)], axis=-1)

    def ratio(ab):
        c = creepage_coefficients(ab, NU)
        fy = B.full_sliding(ab, d, (c.c11, c.c22, c.c23, c.c33))[:, 1]
        return ((fy[0] - fy[1]) / (step / 4)) / ((fy[2] - fy[3]) / step)

    assert ratio(0.05) > 2.0 and ratio(0.1) > 1.3
    for ab in (0.3, 1.0, 5.0, 20.0):
        assert ratio(ab) == pytest.approx(1.0, abs=0.02)


def test_split_pole_step_follows_full_sliding_near_pure_spin(tab):
    """The split beta step next to the poles (DEFAULT_GRID pole_split = 1) follows that bend: in
    full sliding (r = 1e9) at the a/b = 0.05 node, along meridians from pure spin out to three
    steps, the table is within 0.004 mu fn of the quadrature; the same node values without the
    split rows (uniform steps pi/48) err 0.026 in Fy there, beyond the aim of 0.01."""
    uniform = [i for i, v in enumerate(tab.beta)
               if np.isclose(v, B.beta_nodes(49), atol=1e-12).any()]
    arr = dict(format=B.FORMAT, nu=tab.nu, ab=tab.ab, beta=tab.beta[uniform], C=tab.C,
               Q=tab.Q[:, :, :, uniform], mesh=tab.mesh)
    coarse = ExactTable(arr, "without the split rows")
    ab = float(tab.ab[0])
    c = creepage_coefficients(ab, NU)
    step = math.pi / 48
    be = 0.5 * math.pi - np.linspace(0.0, 3 * step, 25)
    err = {}
    for name, t in (("split", tab), ("uniform", coarse)):
        e = 0.0
        for th in np.radians([30.0, 60.0, 85.8]):
            d = np.stack([np.cos(be) * math.cos(th), np.cos(be) * math.sin(th), np.sin(be)], -1)
            q = B.full_sliding(ab, d, (c.c11, c.c22, c.c23, c.c33))
            for k in range(be.size):
                a, b, xi, eta, phi = creepages(t, ab, d[k], 1e9)
                f = norm(t.totals(a, b, 60e3, xi, eta, phi, 0.3, G, NU), a, b, 60e3, 0.3)
                e = max(e, np.abs(f - q[k]).max())
        err[name] = e
    assert err["split"] < 4e-3 and err["uniform"] > 0.01, err


def _derivative_jump(f, x0, h=1e-6):
    """Difference of the one-sided derivatives of f at x0 (f: float -> array)."""
    return (f(x0 + h) - f(x0)) / h - (f(x0) - f(x0 - h)) / h


def test_c1_across_folds_knots_and_poles(tab):
    """Continuous first derivatives: one-sided derivatives agree across the folds xi = 0 and
    eta = 0, across a knot in t, in a/b and in beta (the split steps at the poles), and through
    the pure-spin pole (to O(h) of the
    second derivative, h = 1e-6 of the scaled unit)."""
    fn, mu, sab = 60e3, 0.3, 5e-3
    ab0 = float(tab.ab[12])
    c = (tab.C[12, 0], tab.C[12, 1], math.hypot(tab.C[12, 2], tab.C[12, 3]))
    a, b = sab * math.sqrt(ab0), sab / math.sqrt(ab0)
    k = G * a * b / (3 * mu * fn)

    def F(s, ab=ab0):
        aa, bb = sab * math.sqrt(ab), sab / math.sqrt(ab)
        kk = G * aa * bb / (3 * mu * fn)
        return norm(tab.totals(aa, bb, fn, s[0] / (c[0] * kk), s[1] / (c[1] * kk),
                               s[2] / (c[2] * kk * sab), mu, G, NU), aa, bb, fn, mu)

    base = np.array([0.0, 0.5, 0.3])

    def along_beta(be, th=0.3, r=0.5):
        return F(r * np.array([math.cos(be) * math.cos(th), math.cos(be) * math.sin(th),
                               math.sin(be)]))

    checks = [
        (along_beta, float(tab.beta[1])),                         # beta knot of the split step
        (along_beta, float(tab.beta[2])),                         # its end, where steps double
        (along_beta, float(tab.beta[-3])),
        (lambda x: F(base + (x, 0, 0)), 0.0),                     # fold xi' = 0
        (lambda x: F((0.4, x, 0.2)), 0.0),                        # fold eta' = 0 (phi' != 0)
        (lambda x: F((0.4, x, 0.0)), 0.0),                        # fold eta' = 0 (phi' = 0)
        (lambda x: F((x, 0.0, 0.8)), 0.0),                        # pole (pure spin), along xi'
        (lambda x: F((0.0, x, 0.8)), 0.0),                        # pole, along eta'
        # knot t = 3/14 along the magnitude of a general direction
        (lambda x: F(np.array([0.5, 0.6, -0.62]) / np.linalg.norm([0.5, 0.6, -0.62]) * x),
         (3 / 14) / (1 - 3 / 14)),
        (lambda x: F((0.3, 0.2, 0.1), ab=math.exp(x)), math.log(float(tab.ab[13]))),  # a/b knot
    ]
    for f, x0 in checks:
        jump = _derivative_jump(f, x0)
        slope = np.abs((f(x0 + 1e-3) - f(x0 - 1e-3)) / 2e-3).max() + 1.0
        assert np.abs(jump).max() < 1e-3 * slope, (x0, jump)


@pytest.mark.parametrize("xi", [1e5, 1e300, -1.7e308])
def test_huge_creepage_gives_full_sliding(xi):
    """Pure longitudinal creepage far beyond saturation: fx = -sign(xi) mu fn (full sliding,
    Kalker 1990 ch. 1), fy = mz = 0; to 1e-6 (the elastic share of the slip, ~1/r, at the
    slip scale creep_forces caps huge creepages to)."""
    r = wheelrail.creep_forces(6e-3, 4e-3, 50e3, xi, 0.0, 0.0, mu=0.3, method="exact-table")
    assert r.fx == pytest.approx(-math.copysign(0.3 * 50e3, xi), rel=1e-6)
    assert abs(r.fy) < 1e-9 * 50e3 and abs(r.mz) < 1e-9 * 50e3 * 6e-3


def test_out_of_range_raises_and_kernel_returns_nan(tab):
    kw = dict(mu=0.3, method="exact-table")
    with pytest.raises(ValueError, match=r"a/b.*0\.05.*20"):
        wheelrail.creep_forces(10e-3, 0.4e-3, 50e3, 1e-3, 0, 0, **kw)
    with pytest.raises(ValueError, match=r"a/b"):
        wheelrail.creep_forces(0.4e-3, 10e-3, 50e3, 1e-3, 0, 0, **kw)
    with pytest.raises(ValueError, match=r"nu = 0\.3.*0\.28"):
        wheelrail.creep_forces(5e-3, 4e-3, 50e3, 1e-3, 0, 0, nu=0.3, **kw)
    with pytest.raises(ValueError, match="option"):
        wheelrail.creep_forces(5e-3, 4e-3, 50e3, 1e-3, 0, 0, grid_shape=3, **kw)
    coef, ccoef, meta = tab.arrays()
    assert all(math.isnan(v) for v in exact_table_totals(coef, ccoef, meta, 10e-3, 0.4e-3,
                                                         5e4, 1e-3, 0, 0, 0.3, G, NU))
    assert all(math.isnan(v) for v in exact_table_totals(coef, ccoef, meta, 5e-3, 4e-3,
                                                         5e4, 1e-3, 0, 0, 0.3, G, 0.3))
    assert exact_table_totals(coef, ccoef, meta, 5e-3, 4e-3, 0.0, 1e-3, 0, 0, 0.3, G, NU) \
        == (0.0, 0.0, 0.0)


def test_method_registered_and_in_the_kernel_table(tab):
    m = {c.name: c for c in kernels.CREEP_METHODS}["exact-table"]
    assert m.kernel is exact_table_totals and kernels.M_EXACT_TABLE == m.id
    assert "exact-table" in wheelrail.methods()
    r = wheelrail.creep_forces(6e-3, 4e-3, 50e3, 1e-3, -2e-3, 0.5, mu=0.3,
                               method="exact-table")
    f = tab.totals(6e-3, 4e-3, 50e3, 1e-3, -2e-3, 0.5, 0.3, G, NU)
    assert (r.fx, r.fy, r.mz) == pytest.approx(f, rel=1e-12)


def test_spline_pieces():
    """Not-a-knot and periodic cubic splines reproduce cubics / trigonometric data, and the
    torus unfolding is consistent with the folds."""
    x = np.arange(7.0)
    y = 0.3 * x ** 3 - x ** 2 + 2
    c = spline.fit_1d(y)
    # value and third-derivative continuity: the cubic is reproduced exactly at x = 2.5
    u = 0.5
    w = np.array([(1 - u) ** 3, 3 * u ** 3 - 6 * u ** 2 + 4, -3 * u ** 3 + 3 * u ** 2 + 3 * u + 1,
                  u ** 3]) / 6
    assert w @ c[2:6] == pytest.approx(0.3 * 2.5 ** 3 - 2.5 ** 2 + 2, rel=1e-12)
    n = 16
    th = 2 * math.pi * np.arange(n) / n
    cp = spline.periodic_matrix(n) @ np.cos(th)
    xm = 2 * math.pi * 2.5 / n
    val = w @ cp[np.arange(1, 5) % n]
    assert val == pytest.approx(math.cos(xm), abs=2e-4)
    # torus values of a table whose nodes hold the direction itself (sign-folded) unfold to
    # the direction: Q = (xi', eta', phi') folded gives back (g * folded) = the true vector
    for nth, beta in ((5, B.beta_nodes(9)), (5, B.beta_nodes(9, 2))):
        nbe = beta.size
        Q = np.zeros((nth, nbe, 3))
        for ith, ibe, d in B.directions(nth, beta):
            Q[ith, ibe] = d
        for ibe in (0, nbe - 1):
            Q[:, ibe] = Q[0, ibe]
        T = spline.torus_values(Q, beta)
        th = 0.5 * math.pi / (nth - 1) * np.arange(T.shape[0])
        be = spline.torus_knots(beta)
        np.testing.assert_allclose(T, spline.direction(th[:, None], be[None, :]), atol=1e-12)


def test_beta_nodes_split_the_steps_next_to_the_poles():
    """nbe uniform nodes and pole_split more, evenly in the step next to each pole; symmetric,
    with beta = 0 and both poles."""
    b = B.beta_nodes(49, 1)
    step = math.pi / 48
    assert b.size == 51 and b[0] == -0.5 * math.pi and b[-1] == 0.5 * math.pi and 0.0 in b
    np.testing.assert_allclose(b, -b[::-1], atol=1e-15)
    np.testing.assert_allclose(np.diff(b)[:3], [step / 2, step / 2, step], rtol=1e-12)
    np.testing.assert_allclose(np.diff(B.beta_nodes(9, 2))[:4], [math.pi / 24] * 3 + [math.pi / 8],
                               rtol=1e-12)
    np.testing.assert_array_equal(B.beta_nodes(49), -0.5 * math.pi + step * np.arange(49))


def test_nonuniform_bspline_weights_and_periodic_fit():
    """The kernel's B-spline weights on non-uniform knots are those of the B-spline basis
    (scipy.interpolate.BSpline.basis_element, Cox-de Boor), on uniform knots the cardinal
    ones; the periodic interpolant on split knots passes through its nodes and reproduces a
    trigonometric function to the spline's accuracy; on uniform knots it is the uniform one."""
    from scipy.interpolate import BSpline

    from wheelrail.exact_table._kernels import _locate, bspline_weights

    kn = np.array([-1.3, -0.4, 0.0, 0.25, 0.9, 1.7, 2.0])
    for x in (0.0, 0.1, 0.2499):
        w = bspline_weights(x, *kn[:6])
        ref = [BSpline.basis_element(kn[j:j + 5], extrapolate=False)(x) for j in range(-1, 3)
               if j >= 0]
        assert sum(w) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(w[1:], ref, atol=1e-14)
    for u in (0.0, 0.3, 0.77):
        np.testing.assert_allclose(bspline_weights(5 + u, 3, 4, 5, 6, 7, 8), _locate(u, 20)[1:],
                                   atol=1e-14)
    n = 24
    K = 2 * math.pi * np.arange(n) / n
    np.testing.assert_allclose(spline.periodic_knots_matrix(K, 2 * math.pi),
                               spline.periodic_matrix(n), atol=1e-12)
    Ks = np.sort(np.concatenate([K, [0.5 * K[1], 2 * math.pi - 0.5 * K[1]]]))
    c = spline.periodic_knots_matrix(Ks, 2 * math.pi) @ np.sin(Ks)
    ext = np.concatenate([Ks[-2:] - 2 * math.pi, Ks, Ks[:3] + 2 * math.pi])

    def val(x):
        i = int(np.searchsorted(Ks, x, side="right")) - 1
        w = bspline_weights(x, *ext[i:i + 6])
        return sum(w[m] * c[(i - 1 + m) % Ks.size] for m in range(4))

    for i, x in enumerate(Ks):
        assert val(x) == pytest.approx(math.sin(x), abs=1e-12)
    xs = np.linspace(0.0, 2 * math.pi, 97, endpoint=False)
    assert max(abs(val(x) - math.sin(x)) for x in xs) < 1e-4


#: the table's accuracy aim: |dFx|, |dFy| <= 0.01 mu fn, |dMz| <= 0.02 mu fn sqrt(ab)
AIM = np.array([0.01, 0.01, 0.02])


def _misses(BT, cases, mesh):
    """Cases (of those with creepage) where exact-table misses :data:`AIM` against the exact
    solver extrapolated from mesh and 2 mesh elements."""
    err = BT.errors(cases, BT.method_forces(cases, "exact-table"), BT.reference(cases, None, mesh))
    fam = np.array([BT.family(c[3], c[4], c[5]) is not None for c in cases])
    return int(np.any(err[fam] > AIM, axis=1).sum())


@pytest.mark.validate
def test_accuracy_on_contacts_test_table():
    """The aim on every case with creepage of CONTACT's 3220-case test table (a/b 0.2-5)
    against the exact solver extrapolated from 20x20 and 40x40 (bench/bench_exact_table.py)."""
    from bench import bench_exact_table as BT

    if not (BT.REPO.parent / "shared" / "contact-examples" / "test_table_mx11.ref_fx").exists():
        pytest.skip("../shared/contact-examples/test_table_mx11.ref_fx absent: CONTACT's test "
                    "table defines the cases")
    assert _misses(BT, BT.contact_table_cases(), 20) == 0


@pytest.mark.validate
def test_accuracy_on_held_out_cases():
    """The aim on every held-out random case at a/b >= 0.35 against the 20/40 and the 40/80
    extrapolations (bench/bench_exact_table.py held_out_cases; below 0.35: the next test)."""
    from bench import bench_exact_table as BT

    held = [c for c in BT.held_out_cases() if c[0] / c[1] >= BT.AB_ELONGATED]
    assert len(held) > 200
    assert _misses(BT, held, 20) == 0 and _misses(BT, held, 40) == 0


@pytest.mark.validate
def test_accuracy_at_extreme_elongation():
    """The same aim on the held-out cases at a/b < 0.35 against the exact solver extrapolated
    from 80x80 and 160x160 (the 20/40 extrapolation is not converged there, so the table's nodes
    there are 40/80 solves; bench/bench_exact_table.py elongated_check). Near pure spin in deep
    full sliding it needs the split beta step at the poles
    (test_split_pole_step_follows_full_sliding_near_pure_spin)."""
    from bench import bench_exact_table as BT

    held = [c for c in BT.held_out_cases() if c[0] / c[1] < BT.AB_ELONGATED]
    assert len(held) > 100
    assert _misses(BT, held, 80) == 0


@pytest.mark.validate
def test_fy_has_a_corner_where_the_adhesion_area_collapses(solver):
    """Why no smooth table meets 0.01 mu fn everywhere: with spin against lateral creepage the
    exact theory's Fy rises with the creepage's magnitude, then the adhesion area collapses
    within a few per cent of the magnitude and Fy turns down at a corner. a/b = 5, scaled
    direction (0, 0.24, -0.97) (the table's coordinates, module doc of wheelrail.exact_table),
    80x80 solves warm-started along the ramp: Fy's slope per unit scaled magnitude falls from
    +1.8 to -0.6 within dr = 0.02 while the share of the patch in adhesion falls from 48 % to
    6 %; on 40x40 the slope after the turn is only -0.25 (adhesion 17 %): the turn sharpens from
    40x40 to 80x80, as a corner of the continuum solution would. A spline with
    continuous first derivatives rounds such a corner off by an error proportional to its node
    spacing (docs/validation/exact_table.md, "Accuracy")."""
    ab, d = 5.0, np.array([0.0, 0.24, -0.97])
    d /= np.linalg.norm(d)
    lc = creepage_coefficients(ab, NU)
    cp = math.hypot(lc.c23, lc.c33)
    sab, fn, mu = 5e-3, 60e3, 0.3
    a, b = sab * math.sqrt(ab), sab / math.sqrt(ab)
    k = solver.G * a * b / (3 * mu * fn)

    def ramp(m, rs):
        out, res = [], None
        for r in rs:
            res = solver.solve_hertz(a, b, fn, r * d[0] / (lc.c11 * k), r * d[1] / (lc.c22 * k),
                                     r * d[2] / (cp * k * sab), mu=mu, grid=(m, m), init=res,
                                     maxit=5000)
            out.append((res.fy / (mu * fn), float(np.mean(res.adhesion[res.pn > 0]))))
        return np.array(out)

    rs = (0.365, 0.370, 0.390, 0.395)
    f80 = ramp(80, rs)
    left, right = (f80[1, 0] - f80[0, 0]) / 0.005, (f80[3, 0] - f80[2, 0]) / 0.005
    assert left > 1.5 and right < -0.3, (left, right)
    assert f80[1, 1] > 0.4 and f80[2, 1] < 0.1, f80[:, 1]
    f40 = ramp(40, rs)
    right40 = (f40[3, 0] - f40[2, 0]) / 0.005
    assert right < right40, (right, right40)
