"""FASTSIM against the linear theory, the simplified theory's closed form, full slip and symmetry."""
import math

import numpy as np
import pytest

from wheelrail import analytic, creep_forces, kalker
from wheelrail import _fastsim_kernels as fk
from wheelrail.fastsim import fastsim_batch

A, B, FN, MU, E, NU = 0.006, 0.008, 1.0e5, 0.3, 2.1e11, 0.28
G = E / (2 * (1 + NU))


def _rel_err(method, xi, eta, phi, m, comp):
    r = creep_forces(A, B, FN, xi, eta, phi, mu=MU, method=method, grid=(m, m))
    lin = creep_forces(A, B, FN, xi, eta, phi, mu=MU, method="linear")
    return getattr(r, comp) / getattr(lin, comp) - 1.0


@pytest.mark.parametrize("method", ["fastsim", "fastsim-elliptic"])
@pytest.mark.parametrize("case,comp", [((1e-7, 0, 0), "fx"), ((0, 1e-7, 0), "fy"),
                                       ((0, 0, 1e-6), "fy")])
def test_vanishing_creepage_converges_to_linear_theory(method, case, comp):
    # At vanishing creepage FASTSIM with L1, L2, L3 of eq. 8 must tend to Kalker's linear
    # theory (eq. 5 = eq. 7 with eq. 8). Convergence study on grids m x m, m = 10 ... 160:
    # the error falls as m^-p with the observed order p >= 1.9 (midpoint rule across the
    # strips; spin: the strip integrand (1 - y^2/b^2)^(3/2) still gives ~2).
    ms = [10, 20, 40, 80, 160]
    errs = np.array([abs(_rel_err(method, *case, m, comp)) for m in ms])
    orders = np.log2(errs[:-1] / errs[1:])
    assert errs[-1] < 5e-5
    assert np.all(orders > 1.9), orders


@pytest.mark.parametrize("xi", [1e-4, 5e-4, 1e-3, 3e-3, 2e-2])
def test_pure_longitudinal_converges_to_closed_form(xi):
    # Closed form of the simplified theory with the parabolic bound (analytic.simplified_longitudinal)
    L1, _, _ = fk.flexibilities(A, B, G, NU)
    ref = analytic.simplified_longitudinal(A, B, FN, xi, MU, L1)
    errs = [abs(creep_forces(A, B, FN, xi, 0, 0, mu=MU, grid=(m, m)).fx / ref - 1)
            for m in (20, 80, 320)]
    # grid-converged: 1e-3 at 80x80, 1e-4 at 320x320, and decreasing
    assert errs[1] < 1e-3 and errs[2] < 1.5e-4 and errs[2] <= errs[0] + 1e-12


@pytest.mark.parametrize("method", ["fastsim", "fastsim-elliptic"])
@pytest.mark.parametrize("flexibility", ["single", "three"])
@pytest.mark.parametrize("direction", [0.0, 0.7, 2.0, 3.5])
def test_full_slip_saturates(method, flexibility, direction):
    # Large creepage, no spin: the whole patch slips and |F| -> mu fn (Coulomb).
    c = 0.5
    xi, eta = c * math.cos(direction), c * math.sin(direction)
    r = creep_forces(A, B, FN, xi, eta, 0.0, mu=MU, method=method, grid=(40, 40),
                     flexibility=flexibility)
    F = math.hypot(r.fx, r.fy)
    assert F <= MU * FN * (1 + 1e-12)
    assert F / (MU * FN) > 0.998
    assert r.slip_fraction > 0.95
    ang = math.atan2(-r.fy, -r.fx)
    if flexibility == "single":
        # one flexibility: the traction is exactly opposite to the rigid slip (xi, eta)
        expect = direction
    else:
        # three flexibilities (eq. 8): FASTSIM's traction grows along (xi/L1, eta/L2), so at
        # saturation it points there, a known artefact of the variant (documented in
        # wheelrail/fastsim.py); for this a/b it is a few degrees off the slip direction
        L1, L2, _ = fk.flexibilities(A, B, G, NU)
        expect = math.atan2(eta / L2, xi / L1)
    assert abs(math.remainder(ang - expect, 2 * math.pi)) < 2e-3


@pytest.mark.parametrize("method", ["fastsim", "fastsim-elliptic"])
def test_symmetries(method):
    kw = dict(mu=MU, method=method, grid=(16, 12))
    base = creep_forces(A, B, FN, 2e-4, -3e-4, 0.8, **kw)
    # reversing every creepage reverses every force
    neg = creep_forces(A, B, FN, -2e-4, 3e-4, -0.8, **kw)
    assert (neg.fx, neg.fy, neg.mz) == pytest.approx((-base.fx, -base.fy, -base.mz), rel=1e-12)
    # mirror in y: (xi, eta, phi) -> (xi, -eta, -phi) gives (fx, -fy, -mz), and the map mirrors
    mir = creep_forces(A, B, FN, 2e-4, 3e-4, -0.8, **kw)
    assert (mir.fx, mir.fy, mir.mz) == pytest.approx((base.fx, -base.fy, -base.mz), rel=1e-12)
    assert np.array_equal(mir.adhesion, base.adhesion[:, ::-1])
    np.testing.assert_allclose(mir.py, -base.py[:, ::-1], rtol=1e-12, atol=1e-6)
    # pure xi gives no lateral force or moment
    r = creep_forces(A, B, FN, 1e-3, 0, 0, **kw)
    assert abs(r.fy) < 1e-9 * abs(r.fx) and abs(r.mz) < 1e-9 * abs(r.fx) * A


@pytest.mark.parametrize("my", [1, 2, 3, 4, 5, 6, 7, 12, 13, 20])
def test_totals_path_counts_every_strip_once(my):
    # the totals kernel marches strips y, -y in pairs and two pairs at a time (odd counts: a
    # middle strip without partner, a pair without a second pair), or, with Kalker's
    # projection on 12 strips or more, every strip in its own vector lane; the map path
    # marches every strip alone: same arithmetic, other summation order
    for bound in (0, 1):
        for flex in (0, 1, 2):
            for march in (0, 1):
                args = (A, B, FN, 1e-3, 2e-3, 1.5, MU, G, NU, 9, my, bound, flex, march)
                t = fk.fastsim_totals_march(*args)
                arrs = [np.empty((9, my)) for _ in range(5)] + [np.empty((9, my), dtype=bool)]
                m = fk.fastsim_map_m(*args, *arrs)
                assert t == pytest.approx(m, rel=1e-12, abs=1e-9)


def test_map_and_totals_paths_agree():
    for bound in (0, 1):
        for flex in (0, 1):
            args = (A, B, FN, 1e-3, 2e-3, 1.5, MU, G, NU, 17, 13, bound, flex)
            t = fk.fastsim_totals(*args)
            arrs = [np.empty((17, 13)) for _ in range(5)] + [np.empty((17, 13), dtype=bool)]
            m = fk.fastsim_map(*args, *arrs)
            # same arithmetic, other summation order (strips paired in the totals path)
            assert t == pytest.approx(m, rel=1e-12, abs=1e-9)
            # the map integrates to the totals
            r = creep_forces(A, B, FN, 1e-3, 2e-3, 1.5, mu=MU, grid=(17, 13),
                             method="fastsim" if bound == 0 else "fastsim-elliptic",
                             flexibility="three" if flex == 0 else "single")
            dA = (2 * A * np.sqrt(1 - (r.y[0] / B) ** 2) / 17) * (2 * B / 13)
            assert np.sum(r.px * dA) == pytest.approx(t[0], rel=1e-12)


def test_single_flexibility_pure_creepage_equals_three():
    # with only xi the weighted L of Kalker 1982 is L1
    a = creep_forces(A, B, FN, 1e-3, 0, 0, mu=MU, flexibility="single")
    b = creep_forces(A, B, FN, 1e-3, 0, 0, mu=MU, flexibility="three")
    assert a.fx == pytest.approx(b.fx, rel=1e-12)


def test_traction_bound_respected_everywhere():
    r = creep_forces(A, B, FN, 2e-3, -1e-3, 3.0, mu=MU, grid=(30, 30))
    p = np.hypot(r.px, r.py)
    assert np.all(p <= MU * r.pn * (1 + 1e-12) + 1e-9)
    # slipping elements sit on the bound
    s = ~r.adhesion
    np.testing.assert_allclose(p[s], MU * r.pn[s], rtol=1e-10)


def test_bound_integrates_to_fn():
    for method in ("fastsim", "fastsim-elliptic"):
        r = creep_forces(A, B, FN, 0, 0, 0, mu=MU, method=method, grid=(9, 7))
        dA = (2 * A * np.sqrt(1 - (r.y[0] / B) ** 2) / 9) * (2 * B / 7)
        assert np.sum(r.pn * dA) == pytest.approx(FN, rel=1e-12)


def test_batch_equals_loop():
    rng = np.random.default_rng(1)
    n = 50
    a = rng.uniform(2e-3, 8e-3, n)
    b = rng.uniform(2e-3, 8e-3, n)
    fn = rng.uniform(0, 1e5, n)
    xi, eta = rng.normal(0, 2e-3, (2, n))
    phi = rng.normal(0, 1, n)
    out = fastsim_batch(a, b, fn, xi, eta, phi, mu=0.3, grid=(12, 10))
    for k in range(n):
        r = creep_forces(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu=0.3, grid=(12, 10),
                         totals_only=True)
        assert (r.fx, r.fy, r.mz) == tuple(out[k])
    with pytest.raises(ValueError, match="fn"):
        fastsim_batch(a, b, -fn, xi, eta, phi, mu=0.3)


def _leading_stick(stick):
    """Per strip (column), the number of elements from the leading edge that adhere."""
    lead = np.zeros(stick.shape[1], dtype=int)
    for j in range(stick.shape[1]):
        while lead[j] < stick.shape[0] and stick[lead[j], j]:
            lead[j] += 1
    return lead


def _random_cases(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        ab = math.exp(rng.uniform(-3.0, 3.0))
        a = 5e-3 * math.sqrt(ab)
        scale = 10.0 ** rng.uniform(-6.0, -1.5)
        xi, eta = rng.normal(0.0, scale, 2) * (rng.random(2) > 0.1)
        phi = rng.normal(0.0, scale) * 10.0 ** rng.uniform(0.0, 3.0)
        yield a, a / ab, rng.uniform(1e3, 1e5), xi, eta, phi, rng.uniform(0.1, 0.5)


def test_closed_form_adhesion_lead_is_the_march_s_own():
    # The totals path takes each strip's leading adhesion zone in closed form (the roots of
    # _adhesion_lead's quadratic) and marches from its last element on; the map path marches
    # every element. The lead must never pass an element the march would let slip, and lose
    # at most the one element it leaves to the march: against the map's stick flags, strip by
    # strip, on random patches from adhesion to full slip.
    mx, my = 20, 20
    for a, b, fn, xi, eta, phi, mu in _random_cases(3000, 11):
        arrs = [np.empty((mx, my)) for _ in range(5)] + [np.empty((mx, my), dtype=bool)]
        fk.fastsim_map(a, b, fn, xi, eta, phi, mu, G, NU, mx, my, 0, 0, *arrs)
        stick = _leading_stick(arrs[5])
        gx, gsx, gy, gsy = fk._slip_gains(a, b, fn, xi, eta, phi, mu, G, NU, 0)
        k = fk._bound_scale(a, b, fn, mu, mx, my, 0) / a ** 2
        dy = 2 * b / my
        for j in range(my):
            y = -b + (j + 0.5) * dy
            s = a * math.sqrt(1 - (y / b) ** 2)
            al = k * k - gsy * gsy / 4
            lead = fk._adhesion_lead(gx + gsx * y, gy, gy * gsy, al, 0.5 / al if al > 0 else 0.0,
                                     s, mx / (2 * s), mx)
            assert lead <= stick[j], (a, b, xi, eta, phi, j)
            if 0 < stick[j] < mx and stick[j] > 1:
                assert lead >= stick[j] - 1 or lead == 0 and gsy * gsy / 4 >= k * k


def test_outermost_pair_has_the_smallest_lead():
    # the vectorised march (march 0) takes every strip's first n0 elements in closed form, n0
    # the outermost pair's lead: it must not exceed any strip's own lead (_adhesion_lead)
    for mx, my in [(20, 20), (7, 9), (40, 3), (5, 66)]:
        for a, b, fn, xi, eta, phi, mu in _random_cases(1000, 13):
            gx, gsx, gy, gsy = fk._slip_gains(a, b, fn, xi, eta, phi, mu, G, NU, 0)
            k = fk._bound_scale(a, b, fn, mu, mx, my, 0) / a ** 2
            al = k * k - gsy * gsy / 4
            h2al = 0.5 / al if al > 0 else 0.0
            dy = 2 * b / my
            leads = []
            for j in range(my):
                y = -b + (j + 0.5) * dy
                s = a * math.sqrt(1 - (y / b) ** 2)
                leads.append(fk._adhesion_lead(gx + gsx * y, gy, gy * gsy, al, h2al, s,
                                               mx / (2 * s), mx))
            y0 = -b + 0.5 * dy
            n0 = fk._pair_lead(0, gx, gsx, gy, gy * gsy, al, h2al, y0,
                               a * math.sqrt(1 - (y0 / b) ** 2), mx)
            assert n0 == min(leads), (a, b, xi, eta, phi)


@pytest.mark.parametrize("grid", [(20, 20), (7, 9), (1, 1), (40, 3), (3, 40), (6, 6), (5, 66), (4, 70),
                                  (1, 12), (20, 13), (9, 65)])
@pytest.mark.parametrize("march,bound", [(0, 0), (1, 0), (0, 1), (1, 1)])
def test_closed_form_lead_totals_equal_the_element_march(grid, march, bound):
    # the totals (closed-form lead, then the march: side by side across strips for march 0,
    # paired for march 1) against the map (every element marched, strip by strip): equal to
    # round-off on random patches
    mx, my = grid
    for a, b, fn, xi, eta, phi, mu in _random_cases(500, 12):
        t = fk.fastsim_totals_march(a, b, fn, xi, eta, phi, mu, G, NU, mx, my, bound, 0, march)
        arrs = [np.empty((mx, my)) for _ in range(5)] + [np.empty((mx, my), dtype=bool)]
        m = fk.fastsim_map_m(a, b, fn, xi, eta, phi, mu, G, NU, mx, my, bound, 0, march, *arrs)
        assert np.max(np.abs(np.subtract(t, m))) <= 1e-12 * mu * fn
        if march == 0:
            # a workspace too narrow or too short for the lanes: the strips' own march
            for w in (np.empty((fk.LANE_ROWS, 0)), np.empty((fk.LANE_ROWS - 1, my))):
                s = fk.fastsim_totals_ws(a, b, fn, xi, eta, phi, mu, G, NU, mx, my, bound, 0, w)
                assert np.max(np.abs(np.subtract(s, m))) <= 1e-12 * mu * fn


@pytest.mark.parametrize("mx,my", [(20, 20), (1, 1), (7, 2), (3, 1024), (5, 1100)])
def test_bound_scale_strip_sums_equal_the_strip_loop(mx, my):
    # the parabolic bound's integral from the tabulated strip sums (my < 1025) against the
    # sum of each strip's closed form; both must integrate the bound to fn on the grid
    a, b = 0.006, 0.004
    dy = 2 * b / my
    total = 0.0
    for j in range(my):
        y = -b + (j + 0.5) * dy
        s = a * math.sqrt(1 - (y / b) ** 2)
        total += dy * (4 / 3) * s ** 3 / a ** 2 * (1 + 0.5 / mx ** 2)
    assert fk._bound_scale(a, b, FN, MU, mx, my, 0) == pytest.approx(MU * FN / total, rel=1e-13)
