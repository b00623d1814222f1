"""Exact-theory solver (wheelrail.exact): NORM, steady-rolling TANG, method "exact".

References (each test names its own): Hertz (1882) via the ellipse of wheelrail.exact's gap;
Carter (1926) two-dimensional rolling; CONTACT's reference outputs (Vollebregt, eve70a/CONTACT,
Apache-2.0, examples carter2d.ref_out and test_table_mx11.ref_fx in ../shared/contact-examples);
Kalker (1990) Table E.3 creepage coefficients via wheelrail.kalker.
"""
import math
import sys
import pathlib

import numpy as np
import pytest

import wheelrail
from wheelrail import kalker
from wheelrail.exact import ConvergenceError, ExactSolver, Grid
from wheelrail.exact import _hertz_contact as HC
from wheelrail.exact import _influence_kernels as IK
from wheelrail.exact import _tangential_kernels as TK
from wheelrail.exact import _workspace as WK
from wheelrail.exact.solver import SPIN_SHIFT

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import _contact_table as T  # noqa: E402
from tests.conftest import shared_path  # noqa: E402

G, NU = 82000e6, 0.28
E = 2 * G * (1 + NU)


@pytest.fixture(scope="module")
def solver():
    return ExactSolver(E=E, nu=NU)


# -- normal problem -----------------------------------------------------------------------------
@pytest.mark.parametrize("ab", [0.3, 1.0, 4.0])
def test_norm_reproduces_hertz(solver, ab):
    """Discrete NORM on the Hertz gap: force exact, p_max, area and pressure converge to Hertz."""
    a, fn = 6e-3, 50e3
    b = a / ab
    p0 = 1.5 * fn / (math.pi * a * b)
    errs = []
    for m in (20, 40):
        g = Grid.around_ellipse(a, b, m, m, 0.1)
        r = solver.solve_normal(g, solver.hertz_gap(g, a, b, fn), fn=fn)
        assert r.converged
        assert r.fn == pytest.approx(fn, rel=1e-12)
        X, Y = g.mesh()
        ph = p0 * np.sqrt(np.clip(1 - (X / a) ** 2 - (Y / b) ** 2, 0, None))
        errs.append(np.abs(r.pn - ph).max() / p0)
        area = r.contact.sum() * g.area
        assert area == pytest.approx(math.pi * a * b, rel=4.0 / m)
    assert errs[1] < errs[0]          # converges under refinement
    assert errs[1] < 0.1              # 40 x 40: within 10 % of p0 everywhere (edge elements)


def test_norm_prescribed_approach_matches_force(solver):
    a = b = 5e-3
    fn = 30e3
    g = Grid.around_ellipse(a, b, 24, 24, 0.2)
    h = solver.hertz_gap(g, a, b, fn)
    r1 = solver.solve_normal(g, h, fn=fn)
    r2 = solver.solve_normal(g, h, approach=r1.approach)
    assert r2.fn == pytest.approx(fn, rel=1e-6)
    np.testing.assert_allclose(r2.pn, r1.pn, atol=1e-6 * r1.pn.max())


def test_norm_complementarity_non_hertzian(solver):
    """Discrete NORM conditions on a non-Hertzian gap (two bumps: two contact patches):
    p >= 0, deformed gap e = h + A p - delta >= 0, e = 0 where p > 0 (Kalker 1990, sec. 5)."""
    g = Grid.from_bounds(-8e-3, 8e-3, -6e-3, 6e-3, 32, 24)
    X, Y = g.mesh()
    h = np.minimum(20 * (X - 3e-3) ** 2 + 15 * Y ** 2, 25 * (X + 3e-3) ** 2 + 10 * Y ** 2 + 2e-6)
    r = solver.solve_normal(g, h, fn=40e3)
    assert r.converged and r.fn == pytest.approx(40e3, rel=1e-12)
    lab = r.contact
    # two separate patches: contact on both sides of x = 0, none at x = 0
    assert lab[X < -2e-3].any() and lab[X > 2e-3].any() and not lab[np.abs(X) < 2.5e-4].any()
    _, An_hat, *_ = solver.kernels(g)
    e = h + IK.convolve(r.pn, An_hat, g.dx / solver.G) - r.approach
    assert np.all(r.pn >= 0)
    assert e.min() >= -1e-6 * r.approach
    assert np.abs(e[lab]).max() <= 1e-6 * r.approach


# -- CONTACT's published results -----------------------------------------------------------------
def test_contact_test_table_all_3220_cases(solver):
    """All 3220 cases of CONTACT's test_table_mx11.ref_fx reproduced to print accuracy.

    Same grid (11 x 11 over mx/(mx-4) times the ellipse box), same NORM, same upwind TANG and
    CONTACT's default upstream offset 1/6 element of the spin term (``spin_shift``): forces
    to the 6 printed decimals, the slip percentage to its printed decimal.
    """
    rows = T.read(shared_path("contact-examples", "test_table_mx11.ref_fx"))
    worst = 0.0
    worst_slip = 0.0
    for ie, isp, ia, im, fx, fy, mz, slip in rows:
        a, b, xi, eta, phi, cp = T.case(ie, isp, ia, im, solver)
        r = solver.solve_hertz(a, b, T.FN, xi, eta, phi, mu=T.MU, grid=(11, 11),
                               margin=4.0 / 7.0, tol=1e-9)
        worst = max(worst, abs(r.fx / (T.MU * T.FN) - fx), abs(r.fy / (T.MU * T.FN) - fy),
                    abs(r.mz / (T.MU * T.FN * cp) - mz))
        worst_slip = max(worst_slip, abs(100 * r.slip_fraction - slip))
    # the file prints 6 decimals (half a unit: 5e-7); measured worst 5.5e-7 (49 of the 3220 cases
    # just above 5e-7: the print's rounding plus both solvers' stopping tolerances): 1e-6
    assert worst < 1e-6
    assert worst_slip < 0.051


def _printed(tok):
    """Value and half a unit of the last printed digit of a number like -0.2588 or -7.015E-03."""
    m = tok.upper().split("E")
    dec = len(m[0].split(".")[1]) if "." in m[0] else 0
    exp = int(m[1]) if len(m) > 1 else 0
    return float(tok), 0.5 * 10.0 ** (exp - dec)


def test_contact_tractcurv_creep_force_curve(solver):
    """CONTACT example tractcurv (user guide sec. 5.9; Eurosprinter case of Polach 2005 and
    Vollebregt 2014): first series, original Kalker theory with Coulomb friction mu = 0.33,
    fn = 106.7 kN, curvature A = 0.0008 1/mm, a/b = 0.5, 48 x 44 elements over 1.1 times the
    ellipse's box, 30 longitudinal creepages 1e-5 ... 0.25. Fx/(mu fn) of tractcurv.ref_out
    reproduced to its printed digits."""
    inp = shared_path("contact-examples", "tractcurv.inp").read_text().splitlines()
    out = shared_path("contact-examples", "tractcurv.ref_out").read_text().splitlines()
    end = next(i for i, l in enumerate(inp) if "Second series" in l)
    cksi = [float(l.split()[1]) for l in inp[:end] if "FN, CKSI" in l]
    ref = [_printed(out[i + 1].split()[1]) for i, l in enumerate(out) if "FX/FSTAT/FN" in l]
    assert len(cksi) == 30
    fn, mu = 106700.0, 0.33
    # semi-axes from A = 0.0008 1/mm and b = 2a (A scales as 1/a^3 at fixed a/b and fn)
    a0 = 6e-3
    A0, _ = HC.hertz_curvatures(a0, 2 * a0, fn, solver.G / (1 - solver.nu))
    a = a0 * (A0 / 0.8) ** (1.0 / 3.0)
    assert a * 1e3 == pytest.approx(6.304, abs=5e-4)        # printed AA
    r = None
    for c, (fx, half) in zip(cksi, ref[:30]):
        r = solver.solve_hertz(a, 2 * a, fn, c, 0.0, 0.0, mu=mu, grid=(48, 44), margin=0.1,
                               init=r)
        assert abs(r.fx / (mu * fn) - fx) <= half * 1.0001, (c, r.fx / (mu * fn), fx)


def test_contact_fastsim_example_exact_case():
    """CONTACT example fastsim.inp (user guide sec. 5.13), first case, exact theory: a = 8 mm,
    b = 4 mm, fn = 82 kN, 44 x 44 over 1.1 times the ellipse's box, eta = -0.000625,
    phi = 0.000625 rad/mm, mu = 0.3, G = 82 GPa. fastsim.ref_out prints Fx = 0,
    Fy = -1.494E+04 N (Fy/(mu Fn) = -0.6074), Mz = -4.821E+04 N mm, p_max = 1223 N/mm²."""
    out = shared_path("contact-examples", "fastsim.ref_out").read_text().splitlines()
    i = next(k for k, l in enumerate(out) if "FX/FSTAT/FN" in l)
    fy_ref = _printed(out[i + 1].split()[2])
    fn_, fx_, fy_, mz_ = (_printed(t) for t in out[i - 1].split()[:4])
    s = ExactSolver(E=E, nu=NU)
    r = s.solve_hertz(8e-3, 4e-3, 82000.0, 0.0, -0.000625, 0.625, mu=0.3, grid=(44, 44),
                      margin=0.1)
    assert abs(r.fx) <= fx_[1] + 1e-6
    assert abs(r.fy / (0.3 * 82000.0) - fy_ref[0]) <= fy_ref[1] * 1.0001
    assert abs(r.fy - fy_[0]) <= fy_[1] * 1.0001
    assert abs(r.mz * 1e3 - mz_[0]) <= mz_[1] * 1.0001             # N mm
    assert abs(r.pn.max() / 1e6 - float(out[i + 1].split()[4])) <= 0.5


def test_contact_carter2d_long_strip(solver):
    """Carter's problem, CONTACT example carter2d: a = 1 mm, p_max = 113.9 N/mm², mu = 0.3,
    xi = -0.4 xi_c; CONTACT's 2-D result Fx/(mu Fn) = 0.6480 on 55 elements of 0.04 mm
    (carter2d.ref_out), Carter's closed form 1 - (1 - 0.4)^2 = 0.64. A strip 40 a long with the
    same pressure reproduces both at its centre line."""
    shared_path("contact-examples", "carter2d.ref_out")
    a, p0, mu = 1e-3, 113.9e6, 0.3
    xic = 2 * mu * p0 / (G / (1 - NU))       # 2 mu p0 / E*, E* = E / (2 (1 - nu^2))
    out = []
    for mx in (55, 110):
        g = Grid.from_bounds(-1.05 * a, 1.05 * a, -20 * a, 20 * a, mx, 21)
        X, _ = g.mesh()
        pn = p0 * np.sqrt(np.clip(1 - (X / a) ** 2, 0, None))
        r = solver.solve_tangential(g, pn, -0.4 * xic, 0.0, 0.0, mu=mu, maxit=2000)
        j = g.my // 2
        out.append(r.px[:, j].sum() / (mu * pn[:, j].sum()))
    # (elements of 2.1 a / 55 = 0.038 mm, not CONTACT's 0.04 mm: its own grid is checked below)
    assert out[0] == pytest.approx(0.6480, abs=5e-4)
    assert abs(out[1] - 0.64) < abs(out[0] - 0.64) / 1.5    # converging to Carter
    assert out[1] == pytest.approx(0.64, abs=1e-3)


def test_contact_carter2d_on_contacts_own_grid(solver):
    """CONTACT example carter2d on its own discretisation (carter2d.inp): MX = 55 elements of
    DX = 0.04 mm, first centre XC1 = -1.05 mm, one row DY = 200 mm wide (here two rows of
    100 mm: our grids need my >= 2), undeformed distance B1 x^2 with B1 = 0.001 1/mm, FN =
    35780 N, CKSI = -0.00024, mu = 0.3, G = 82000 N/mm², nu = 0.28, pressure from NORM.
    Fx/(mu Fn) and PMAX of carter2d.ref_out reproduced to their printed digits."""
    import warnings
    out = shared_path("contact-examples", "carter2d.ref_out").read_text().splitlines()
    i = next(k for k, l in enumerate(out) if "FX/FSTAT/FN" in l)
    tok = out[i + 1].split()
    fx_ref, pmax_ref = _printed(tok[1]), _printed(tok[4])
    g = Grid.from_bounds(-1.07e-3, 1.13e-3, -0.1, 0.1, 55, 2)
    X, _ = g.mesh()
    with warnings.catch_warnings():
        # every element of the full-width rows is on the grid's y edge by construction
        warnings.filterwarnings("ignore", message="NORM: .*edge of the potential contact area")
        n = solver.solve_normal(g, 1.0 * X ** 2, fn=35780.0)       # B1 = 0.001 1/mm = 1 1/m
    r = solver.solve_tangential(g, n.pn, -0.00024, 0.0, 0.0, mu=0.3, maxit=2000)
    assert abs(r.fx / (0.3 * 35780.0) - fx_ref[0]) <= fx_ref[1]      # measured 0.64798
    assert abs(n.pn.max() / 1e6 - pmax_ref[0]) <= pmax_ref[1]          # measured 113.893


def test_tang_solution_satisfies_coulomb_and_adhesion_conditions(solver):
    """Independent check of a TANG solution with the exact slip s = w + B p: adhesion elements
    s = 0 and |p| <= mu pn, slip elements |p| = mu pn and p opposite to s (Kalker 1990, sec. 5;
    eq. 10 of the reference study); also the element solver's residual with the unstiffened
    coefficient, a different fixed-point map with the same solutions."""
    a, b, fn, mu = 6e-3, 4e-3, 60e3, 0.3
    r = solver.solve_hertz(a, b, fn, 4e-4, -3e-4, 0.8, mu=mu, grid=(32, 32), tol=1e-10,
                           maxit=2000)
    g = r.grid
    X, Y = g.mesh()
    Bnear, _, Bxx, Bxy, Byy = solver.kernels(g)
    wx = np.ascontiguousarray(0 * X + 4e-4 - 0.8 * Y)
    wy = np.ascontiguousarray(0 * X - 3e-4 + 0.8 * (X + SPIN_SHIFT * g.dx))
    sx, sy = IK.steady_slip(r.px, r.py, wx, wy, Bxx, Bxy, Byy, 1 / solver.G)
    c, adh = r.contact, r.adhesion
    gmax = mu * r.pn.max()
    smax = np.hypot(sx, sy)[c].max()
    pabs = np.hypot(r.px, r.py)
    assert 0 < adh.sum() < c.sum()
    assert np.hypot(sx, sy)[adh].max() <= 1e-6 * smax
    assert np.all(pabs[c] <= mu * r.pn[c] * (1 + 1e-9) + 1e-9 * gmax)
    sl = c & ~adh
    assert np.abs(pabs[sl] - mu * r.pn[sl]).max() <= 1e-8 * gmax
    cosang = (r.px * sx + r.py * sy)[sl] / (pabs[sl] * np.hypot(sx, sy)[sl])
    assert cosang.max() <= -1 + 1e-6
    dxx = Bnear[0, g.mx - 1, g.my - 1] / solver.G
    dyy = Bnear[2, g.mx - 1, g.my - 1] / solver.G
    res, scl = TK.tang_residual(sx, sy, r.px, r.py, mu * r.pn, c, dxx, dyy, True)
    assert res / scl <= 1e-7


# -- limits --------------------------------------------------------------------------------------
@pytest.mark.parametrize("xi, eta, phi", [(0.05, 0.0, 0.0), (0.03, -0.04, 0.0),
                                          (0.0, 0.05, 2.0), (-0.04, 0.0, -1.0)])
def test_full_slip(solver, xi, eta, phi):
    """Large creepage: full sliding, traction -> -mu pn w/|w| along the rigid slip w (Coulomb).

    Reference: that rigid-slip integral on the same pressure. The elastic part of the slip,
    O(mu p0 / G) ~ 5e-3, changes the slip direction by O(mu p0 / (G |w|)): the deviation must
    fall like 1/|w| (scaling w by 10 divides it by > 5) and vanish without spin for |F|.
    """
    a, b, fn, mu = 6e-3, 4e-3, 60e3, 0.3
    errs = []
    for k in (1.0, 10.0):
        r = solver.solve_hertz(a, b, fn, k * xi, k * eta, k * phi, mu=mu, grid=(24, 24))
        X, Y = r.grid.mesh()
        # the discrete rigid slip: spin term SPIN_SHIFT elements upstream (see solver)
        wx, wy = k * (xi - phi * Y), k * (eta + phi * (X + SPIN_SHIFT * r.grid.dx))
        wn = np.hypot(wx, wy)
        dA = r.grid.area
        ref = (-(mu * r.pn * wx / wn).sum() * dA, -(mu * r.pn * wy / wn).sum() * dA,
               -(mu * r.pn * (X * wy - Y * wx) / wn).sum() * dA / a)
        assert r.slip_fraction == 1.0
        errs.append(max(abs(r.fx - ref[0]), abs(r.fy - ref[1]), abs(r.mz / a - ref[2])) / (mu * fn))
        if phi == 0.0:
            # second order in the direction deviation
            assert math.hypot(r.fx, r.fy) / (mu * fn) == pytest.approx(1.0, abs=1e-4)
    assert errs[1] < errs[0] / 5 + 1e-9
    assert errs[1] < 2e-3


def test_linear_limit_close_to_kalker(solver):
    """Fast check (40 x 40, pure adhesion): C11, C22, C23 within 3 %, C33 within 6 % of Kalker's
    Table E.3 at a/b = 1, approached from above (first-order convergence; measured +1.2, +1.4,
    +1.0, +4.3 %; converged study: validate test)."""
    a = b = 5e-3
    C = _cij(solver, a, b, 40)
    ref = kalker.coefficients(1.0, NU)
    for c, r, tol in zip(C, ref, (0.03, 0.03, 0.03, 0.06)):
        assert c == pytest.approx(r, rel=tol)
        assert c > r


def _cij(solver, a, b, m, margin=0.1):
    fn = 50e3
    c = math.sqrt(a * b)
    eps = 1e-6
    k = dict(mu=math.inf, grid=(m, m), margin=margin, pressure="hertz", maxit=3000, tol=1e-9)
    r1 = solver.solve_hertz(a, b, fn, eps, 0, 0, **k)
    r2 = solver.solve_hertz(a, b, fn, 0, eps, 0, **k)
    r3 = solver.solve_hertz(a, b, fn, 0, 0, eps / c, **k)
    return (-r1.fx / (G * a * b * eps), -r2.fy / (G * a * b * eps),
            -r3.fy / (G * c ** 3 * eps / c), -r3.mz / (G * c ** 4 * eps / c))


# -- robustness ----------------------------------------------------------------------------------
@pytest.mark.parametrize("ab, xi, eta, phi", [(0.05, 1e-3, 0, 0), (20.0, 0, 1e-3, 0),
                                              (1.0, 0, 0, 4.0), (0.2, 0, 1e-3, 10.0),
                                              (5.0, 1e-4, 0, 3.0)])
def test_hard_cases_converge(solver, ab, xi, eta, phi):
    a = 5e-3
    r = solver.solve_hertz(a, a / ab, 40e3, xi, eta, phi, mu=0.3, grid=(24, 24), maxit=1000,
                           tol=1e-8)
    assert r.converged and r.residual <= 1e-8
    assert math.hypot(r.fx, r.fy) <= 0.3 * 40e3 * (1 + 1e-9)


def test_tiny_load_and_zero_load():
    r = wheelrail.creep_forces(1e-5, 1e-5, 1e-6, 1e-3, 0, 0, mu=0.3, method="exact", grid=(16, 16))
    assert r.extra["converged"] and abs(r.fx) <= 0.3e-6 * (1 + 1e-9)
    r0 = wheelrail.creep_forces(1e-3, 1e-3, 0.0, 1e-3, 0, 0, mu=0.3, method="exact")
    assert r0.fx == 0.0 and r0.fy == 0.0


def test_non_convergence_is_loud(solver):
    with pytest.raises(ConvergenceError, match="TANG did not converge"):
        solver.solve_hertz(6e-3, 4e-3, 60e3, 1e-4, 0, 1.0, mu=0.3, grid=(24, 24), maxit=3)
    r = solver.solve_hertz(6e-3, 4e-3, 60e3, 1e-4, 0, 1.0, mu=0.3, grid=(24, 24), maxit=3,
                           on_fail="return")
    assert not r.converged and r.residual > 1e-8


def test_bad_input():
    g = Grid.around_ellipse(1e-3, 1e-3, 8, 8)
    s = ExactSolver()
    with pytest.raises(ValueError, match="pn must have shape"):
        s.solve_tangential(g, np.ones((4, 4)), 0, 0, 0, mu=0.3)
    with pytest.raises(ValueError, match="pn must be >= 0"):
        s.solve_tangential(g, -np.ones((8, 8)), 0, 0, 0, mu=0.3)
    with pytest.raises(ValueError, match="exactly one of fn"):
        s.solve_normal(g, np.zeros((8, 8)))
    with pytest.raises(ValueError, match="margin"):
        Grid.around_ellipse(1e-3, 1e-3, 8, 8, margin=-1)
    with pytest.raises(ValueError, match="options"):
        wheelrail.creep_forces(1e-3, 1e-3, 1e3, 0, 0, 0, mu=0.3, method="exact", foo=1)


# -- warm start, API, numba entry -----------------------------------------------------------------
def test_warm_start_same_solution_fewer_iterations():
    kw = dict(mu=0.3, E=E, nu=NU, method="exact", grid=(30, 30), tol=1e-9)
    r0 = wheelrail.creep_forces(6e-3, 4e-3, 60e3, 1e-3, 5e-4, 0.5, **kw)
    cold = wheelrail.creep_forces(6e-3, 4e-3, 60e3, 1.01e-3, 5e-4, 0.5, **kw)
    warm = wheelrail.creep_forces(6e-3, 4e-3, 60e3, 1.01e-3, 5e-4, 0.5, init=r0, **kw)
    assert warm.iterations < cold.iterations
    for q in ("fx", "fy", "mz"):
        assert getattr(warm, q) == pytest.approx(getattr(cold, q), rel=1e-6)
    assert cold.px.shape == (30, 30) and cold.adhesion.dtype == bool
    assert 0.0 < cold.slip_fraction < 1.0


def test_warm_start_kept_slip_is_the_exact_slip_and_box_products_are_exact(solver):
    """The workspace keeps, of a converged solve, its last iterate x with B x: a warm start from
    the returned tractions then begins at x with the slip w + B x, no FFT product. Checked
    against an independent evaluation (``steady_slip`` on the full doubled grid, then one
    ``march``): the first marched tractions of the warm start (maxit 0, accepted by tol = inf)
    equal march(x) with the exact slip for the new creepages; after a change of G (other
    kernel scale, same contact set) the stale slip is not used (march of the passed tractions).
    The slip of the iteration itself comes from FFT products on the contact's bounding box
    (72 x 72 here instead of 80 x 80): the same 1e-10 solution as a solve with the grid's own
    transforms (workspace without the box cache: ``W`` cut before its cache rows)."""
    a, b, fn, mu, m = 6e-3, 4e-3, 60e3, 0.3, 40
    g = Grid.around_ellipse(a, b, m, m, margin=0.1)
    X, Y = g.mesh()
    Bnear, _, Bxx, Bxy, Byy = solver.kernels(g)
    kern = IK.kernel_tables(m, m, (b * m) / (a * m), NU)
    pn = np.zeros((m, m)); px = np.zeros((m, m)); py = np.zeros((m, m))
    ws = WK.new_workspace(m, m, 20)
    args = (mu, G, NU, 0.1, *kern)
    out = HC.solve_hertz_nb(a, b, fn, 1e-3, 0.0, 0.0, *args, pn, px, py, *ws, True, 1e-6,
                                  500, 3.0, 20, 1.0 / 6.0)
    assert out[5] and ws[3][6] == 1
    c = pn > 0
    ii, jj = np.nonzero(c)
    nc = ii.size
    x = np.zeros((2, m, m))
    x[0][ii, jj] = ws[4][WK._R_X, :nc]
    x[1][ii, jj] = ws[4][WK._R_X, nc:2 * nc]

    def first_march(px0, py0, xi, Gm, pn_):
        wx = np.ascontiguousarray(0 * X + xi)
        wy = np.ascontiguousarray(0 * X)
        # the solver projects its start onto this call's bound first
        gb = mu * pn_
        f = np.minimum(1.0, gb / np.maximum(np.hypot(px0, py0), 1e-300))
        px0, py0 = px0 * f, py0 * f
        sx, sy = IK.steady_slip(px0, py0, wx, wy, Bxx, Bxy, Byy, 1 / Gm)
        qx = np.zeros((m, m)); qy = np.zeros((m, m)); ad = np.zeros((m, m), bool)
        TK.march(sx, sy, px0, py0, qx, qy, gb, c, True, Bnear[0, m - 1, m - 1] / Gm,
                       Bnear[2, m - 1, m - 1] / Gm, 3.0, ad)
        return qx, qy

    # kept slip used; stale after a change of G; stale after a lower pressure (the kept iterate
    # lies outside the new bound and would be clipped: the passed tractions are marched)
    for Gm, start, ps in ((G, x, 1.0), (0.9 * G, np.array([px, py]), 1.0),
                          (G, np.array([px, py]), 0.9)):
        ws1 = tuple(w.copy() for w in ws)
        qx, qy = px.copy(), py.copy()
        pn1 = pn * ps
        r = HC.solve_hertz_nb(a, b, fn, 1.01e-3, 0.0, 0.0, mu, Gm, NU, 0.1, *kern, pn1,
                                    qx, qy, *ws1, False, math.inf, 0, 3.0, 20, 1.0 / 6.0)
        assert r[5] and r[3] == 0
        ex, ey = first_march(start[0].copy(), start[1].copy(), 1.01e-3, Gm, pn1)
        scale = mu * pn.max()
        assert np.abs(qx - ex).max() <= 1e-12 * scale and np.abs(qy - ey).max() <= 1e-12 * scale
    # box products against the grid's own transforms, both solved to 1e-10
    res = []
    for rows in (WK.WS_WROWS, WK._R_CACHE):
        wsb = WK.new_workspace(m, m, 20)
        wsb = wsb[:4] + (np.zeros((rows, 2 * m * m)),)
        p2 = np.zeros((m, m)); q2 = np.zeros((m, m))
        res.append(HC.solve_hertz_nb(a, b, fn, 1e-3, 5e-4, 1.0, *args, pn, p2, q2, *wsb,
                                           False, 1e-10, 2000, 3.0, 20, 1.0 / 6.0))
        assert res[-1][5]
    for k in range(3):
        assert res[0][k] == pytest.approx(res[1][k], rel=1e-9, abs=1e-9 * mu * fn)


def test_numba_entry_matches_api(solver):
    a, b, fn, xi, eta, phi, mu = 6e-3, 4e-3, 60e3, 1e-3, -5e-4, 0.8, 0.3
    mx = my = 20
    r = solver.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(mx, my), tol=1e-8)
    kern = IK.kernel_tables(mx, my, (b * mx) / (a * my), NU)
    pn = np.zeros((mx, my)); px = np.zeros((mx, my)); py = np.zeros((mx, my))
    fx, fy, mz, it, res, ok = HC.solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, NU, 0.1,
                                                      *kern, pn, px, py,
                                                      *WK.new_workspace(mx, my, 20),
                                                      True, 1e-8, 500, 3.0, 20,
                                                      1.0 / 6.0)
    assert ok
    assert (fx, fy, mz) == pytest.approx((r.fx, r.fy, r.mz), rel=1e-6)


@pytest.mark.parametrize("m", [20, 80])
def test_tables_without_grid_spectra_give_the_same_solve(m):
    """``kernel_tables(..., grid_spectra=False)`` (the time loop's path) leaves TANG to form its
    spectra from ``Bnear``: on 20x20 the contact box's as always (the same arithmetic: identical
    forces), on 80x80 (margin 0.1: the padded box, 162^2, saves less than 10 % of the doubled
    grid, 160^2) the grid's, which must equal those of the full tables to rounding."""
    a, b, fn, xi, eta, phi, mu = 6e-3, 4e-3, 60e3, 1e-3, -5e-4, 0.8, 0.3
    out = []
    for full in (True, False):
        kern = IK.kernel_tables(m, m, (b * m) / (a * m), NU, full)
        assert (kern[2].shape == (2 * m, m + 1)) == full
        pn = np.zeros((m, m)); px = np.zeros((m, m)); py = np.zeros((m, m))
        r = HC.solve_hertz_nb(a, b, fn, xi, eta, phi, mu, G, NU, 0.1, *kern, pn, px, py,
                                    *WK.new_workspace(m, m, 20), True, 1e-8, 500, 3.0,
                                    20, 1.0 / 6.0)
        assert r[5]
        out.append(r)
    if m == 20:
        assert out[0][:4] == out[1][:4]
    else:
        assert out[0][3] == out[1][3]
        for k in range(3):
            assert out[0][k] == pytest.approx(out[1][k], rel=1e-10, abs=1e-10 * mu * fn)


def test_stateless_numba_totals_match_api():
    """``exact_totals`` (signature of the other ``*_totals`` kernels, used by sim/coupling)."""
    a, b, fn, xi, eta, phi, mu = 6e-3, 4e-3, 60e3, 1e-3, -5e-4, 0.8, 0.3
    r = wheelrail.creep_forces(a, b, fn, xi, eta, phi, mu=mu, E=E, nu=NU, method="exact",
                               grid=(20, 20), tol=1e-8)
    fx, fy, mz = HC.exact_totals(a, b, fn, xi, eta, phi, mu, G, NU, 20, 20)
    assert (fx, fy, mz) == pytest.approx((r.fx, r.fy, r.mz), rel=1e-5, abs=1e-6 * mu * fn)
    assert HC.exact_totals(a, b, 0.0, xi, eta, phi, mu, G, NU, 20, 20) == (0.0, 0.0, 0.0)


def test_method_registered():
    assert "exact" in wheelrail.methods()


def test_force_step_stopping_test_keeps_the_forces():
    """Option ``ftol``: stopping on the force-weighted step sum|f| / sum mu pn (a bound on the
    force change of the last step, in mu fn) stops earlier than the default max-norm test and
    leaves the forces within ftol mu fn of a solve to 1e-10 (convergence study: the same solver
    tightened), cold and warm-started."""
    s = ExactSolver(E=E, nu=NU)
    a, b, fn, mu = 6e-3, 4e-3, 60e3, 0.3
    for xi, eta, phi in ((1e-3, 0.0, 0.0), (4e-4, -3e-4, 0.8)):
        ref = s.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(32, 32), tol=1e-10, maxit=3000)
        prev = s.solve_hertz(a, b, fn, 0.99 * xi, 0.99 * eta, 0.99 * phi, mu=mu, grid=(32, 32))
        for init in (None, prev):
            r0 = s.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(32, 32), init=init)
            init2 = None if init is None else s.solve_hertz(a, b, fn, 0.99 * xi, 0.99 * eta,
                                                            0.99 * phi, mu=mu, grid=(32, 32))
            r = s.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(32, 32), init=init2, ftol=1e-5)
            assert r.converged and r.iterations < r0.iterations
            err = max(abs(r.fx - ref.fx), abs(r.fy - ref.fy),
                      abs(r.mz - ref.mz) / math.sqrt(a * b)) / (mu * fn)
            assert err <= 1e-5


def _hunting_calls(n=240):
    """A hunting-like sequence of one tread contact's calls, as study_0.18's late cycles give
    them (RK4 stages of 1.5 ms, the third a little apart from the second; 3.2 Hz): fn 24 kN
    +-15 %, the ellipse following it, creepages of a few 1e-4, spin -0.053 +-0.008 1/m."""
    t = np.repeat(np.arange(n // 4) * 1.5e-3, 4) \
        + np.tile([0.0, 0.75e-3, 0.75e-3 + 1e-5, 1.5e-3], n // 4)
    w = 2 * math.pi * 3.2 * t
    fn = 24e3 * (1.0 + 0.15 * np.sin(w + 0.3))
    s = (fn / 24e3) ** (1.0 / 3.0)
    return (3.5e-3 * s, 7e-3 * s * (1.0 + 0.05 * np.sin(w)), fn, 2e-4 + 8e-5 * np.sin(w),
            2.2e-4 * np.cos(w), -0.053 + 0.008 * np.sin(w + 1.0))


def test_force_step_test_keeps_warm_solves_within_ftol_and_accepts_most_starts():
    """The loop's warm solve at the force-step test (``exact_totals_ws``, ftol 1e-4 mu fn, the
    simulation's default) on a hunting-like sequence: every call's forces within ftol mu fn of
    the same call solved cold at the max-step test 1e-9 (convergence study: the solver
    tightened), and after the first calls most solves accept the predicted start at its first
    step: its error then comes from the change of the data. (Returning the marched tractions
    instead of their Anderson iterate, ``_extrapolated``, leaves errors of the order of ftol in
    the kept solves, and 40 % of these calls accept the start.)"""
    from wheelrail import kernels as K
    mx = my = 20
    mu, ftol = 0.3, 1e-4
    ws = (np.zeros((mx, my)), np.zeros((mx, my)), np.zeros((mx, my))) \
        + K.new_workspace(mx, my, K.TOTALS_MEMORY)
    A, B, FN, XI, ETA, PHI = _hunting_calls()
    its, worst = [], 0.0
    for k in range(len(FN)):
        a, b, fn = A[k], B[k], FN[k]
        f = np.array(K.exact_totals_ws(a, b, fn, XI[k], ETA[k], PHI[k], mu, G, NU, mx, my, *ws,
                                       ftol))
        its.append(int(ws[6][8]))
        r = ExactSolver(E=E, nu=NU).solve_hertz(a, b, fn, XI[k], ETA[k], PHI[k], mu=mu,
                                                grid=(mx, my), tol=1e-9, maxit=5000)
        ref = np.array([r.fx, r.fy, r.mz])
        err = np.abs(f - ref) / (mu * fn)
        err[2] /= math.sqrt(a * b)
        worst = max(worst, err.max())
    assert worst <= ftol
    late = np.array(its[40:])
    assert (late == 0).mean() >= 0.6, np.bincount(late)


def test_sequence_predictor_same_solution_fewer_iterations():
    """Third solve of a creepage ramp: the workspace extrapolates from the last two solutions
    (the predictor's data, rigid slip and bound, continue the last change) -> fewer
    iterations than a warm start from the last solution alone, and the same forces as a cold
    solve (both to tol 1e-9)."""
    s = ExactSolver(E=E, nu=NU)
    a, b, fn, mu = 6e-3, 4e-3, 60e3, 0.3
    c = np.array([1e-3, 5e-4, 0.5])
    kw = dict(mu=mu, grid=(30, 30), tol=1e-9, maxit=2000)
    r = None
    for k in (0.98, 0.99):
        r = s.solve_hertz(a, b, fn, *(k * c), init=r, **kw)
    seq = s.solve_hertz(a, b, fn, *c, init=r, **kw)
    one = s.solve_hertz(a, b, fn, *c, init=s.solve_hertz(a, b, fn, *(0.99 * c), **kw), **kw)
    cold = s.solve_hertz(a, b, fn, *c, **kw)
    assert seq.iterations < one.iterations
    for q in ("fx", "fy", "mz"):
        assert getattr(seq, q) == pytest.approx(getattr(cold, q), rel=1e-6)


def test_predictor_combines_several_solves_exactly_on_the_linear_problem():
    """Multi-secant predictor (``tang_steady_ws``): without a friction bound (Kalker's linear
    theory) the tractions are linear in the creepages, so after solves at c0, c0 + e1 and
    c0 + e2 (two independent directions: no two-point secant continues them) the solution at
    c0 + 0.5 e1 + 0.7 e2 is the same affine combination of the three solutions (to their
    tolerance 1e-9): the solve starts there and accepts it within one iteration, where a warm
    start from the last solution alone needs several; forces equal a cold solve's."""
    s = ExactSolver(E=E, nu=NU)
    a, b, fn = 6e-3, 4e-3, 60e3
    c0 = np.array([1e-4, -2e-4, 0.05])
    e1 = np.array([2e-5, 0.0, 0.0])
    e2 = np.array([0.0, 3e-5, 0.02])
    kw = dict(mu=math.inf, grid=(24, 24), tol=1e-9, maxit=2000)
    r = None
    for c in (c0, c0 + e1, c0 + e2):
        r = s.solve_hertz(a, b, fn, *c, init=r, **kw)
    target = c0 + 0.5 * e1 + 0.7 * e2
    seq = s.solve_hertz(a, b, fn, *target, init=r, **kw)
    one = s.solve_hertz(a, b, fn, *target, init=s.solve_hertz(a, b, fn, *(c0 + e2), **kw), **kw)
    cold = s.solve_hertz(a, b, fn, *target, **kw)
    assert seq.converged and seq.iterations <= 1 < 4 <= one.iterations
    for q in ("fx", "fy", "mz"):
        assert getattr(seq, q) == pytest.approx(getattr(cold, q), rel=1e-7)


def test_predictor_scales_the_last_solve_to_scaled_data():
    """TANG is homogeneous of degree one in its data: pressure and creepages scaled together by
    lambda scale the solution by lambda (Coulomb's law and the linear slip are both
    homogeneous). After two solves through one workspace, a third with both scaled by 1.3
    starts from the last solution scaled (the predictor fits the data divided by their bound's
    sum) and is accepted at the first step, where the same solve started from the unscaled last
    solution needs several iterations; its tractions equal 1.3 times the last solution's to the
    tolerance."""
    s = ExactSolver(E=E, nu=NU)
    a, b, fn, lam = 6e-3, 4e-3, 60e3, 1.3
    g = Grid.around_ellipse(a, b, 20, 20, 0.1)
    pn = s.solve_normal(g, s.hertz_gap(g, a, b, fn), fn=fn).pn
    c1 = np.array([4e-4, -2e-4, 0.3])
    c2 = c1 * np.array([1.05, 0.9, 1.1])
    kw = dict(mu=0.3, tol=1e-8)
    r = s.solve_tangential(g, pn, *c1, **kw)
    r = s.solve_tangential(g, pn, *c2, init=r, **kw)
    px2, py2 = r.px.copy(), r.py.copy()
    seq = s.solve_tangential(g, lam * pn, *(lam * c2), init=r, **kw)
    plain = s.solve_tangential(g, lam * pn, *(lam * c2), init=(px2, py2), **kw)
    assert seq.converged and seq.iterations == 0 < 4 <= plain.iterations
    scale = lam * np.abs(px2 + 1j * py2).max()
    assert np.abs(seq.px - lam * px2).max() <= 1e-8 * scale
    assert np.abs(seq.py - lam * py2).max() <= 1e-8 * scale


def test_vectorised_march_equals_element_by_element_march():
    """The row-vectorised march (gathered slip elements, fixed Newton steps, fallback) against
    a plain element-by-element sweep with ``local_solve`` (the definition in its docstring), on
    random slips, tractions and bounds with adhesion and slip elements and a hole in the
    contact."""
    rng = np.random.default_rng(3)
    mx, my = 14, 11
    dxx, dyy, alpha = 0.57, 0.74, 3.0
    for bounded in (True, False):
        sx, sy = rng.normal(size=(2, mx, my))
        px, py = rng.normal(size=(2, mx, my))
        g = rng.uniform(0.0, 3.0, size=(mx, my))
        inc = g > 0.3
        g[~inc] = 0.0
        qx, qy = np.zeros((2, mx, my))
        adh = np.zeros((mx, my), dtype=bool)
        nadh = TK.march(sx, sy, px, py, qx, qy, g, inc, bounded, dxx, dyy, alpha, adh)
        ax, ay = alpha * dxx, alpha * dyy
        rx_, ry_ = np.zeros((2, mx, my))
        dpx, dpy = np.zeros(my), np.zeros(my)
        for i in range(mx - 1, -1, -1):
            for j in range(my):
                if not inc[i, j]:
                    rx_[i, j] = ry_[i, j] = dpx[j] = dpy[j] = 0.0
                    assert not adh[i, j]
                    continue
                tx, ty, a = TK.local_solve(sx[i, j] - ax * (px[i, j] + dpx[j]),
                                                 sy[i, j] - ay * (py[i, j] + dpy[j]), ax, ay,
                                                 g[i, j], bounded)
                rx_[i, j], ry_[i, j] = tx, ty
                assert adh[i, j] == a
                dpx[j], dpy[j] = tx - px[i, j], ty - py[i, j]
        np.testing.assert_allclose(qx, rx_, rtol=0, atol=1e-13 * (1 + np.abs(rx_).max()))
        np.testing.assert_allclose(qy, ry_, rtol=0, atol=1e-13 * (1 + np.abs(ry_).max()))
        assert nadh == adh.sum() and (0 < nadh < inc.sum() if bounded else nadh == inc.sum())
