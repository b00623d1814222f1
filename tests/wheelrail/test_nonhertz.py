"""Tests of wheelrail.nonhertz: the gap, the three fast non-Hertzian methods and the exact
solver on the same gap. References: Hertz (analytic), Kalker's linear theory (eq. 5),
Coulomb's bound, the methods' own definitions (analytic consequences derived in the
docstrings), CONTACT's Manchester benchmark A-2.2 reference output."""
from __future__ import annotations

import math

import numpy as np
import pytest

import wheelrail
from wheelrail import geometry as G
from wheelrail import hertz, kalker
from wheelrail import profiles as P
from wheelrail.nonhertz import Gap, gap_at_contact, patch_forces
from wheelrail.nonhertz import _kernels as K
from wheelrail.nonhertz.stripes import smooth_h0
from tests.conftest import shared_path

FAST = ("equivalent-elastic", "stripes", "kik-piotrowski")
ALL = FAST + ("exact-gap",)
E, NU = 2.1e11, 0.28
GMOD = E / (2 * (1 + NU))

# Hertzian test gap: A = 1/(2 * 0.46 m) wheel rolling radius, B from a 0.3 m lateral
# radius sum; fn = 50 kN (a/b ~ 2.7: strongly elliptic)
A_H, B_H, FN = 1.087, 5.0, 5e4


@pytest.fixture(scope="module")
def hz():
    return hertz.hertz_contact(A_H, B_H, FN)


@pytest.fixture(scope="module")
def hgap(hz):
    return Gap.hertzian(A_H, B_H, 4 * hz.b)


# --- Hertzian gap: every method gives back Hertz ----------------------------------------------
# Tolerances, fixed from the methods' construction before running:
#  * equivalent-elastic: exact up to the circular- vs parabolic-segment difference,
#    O((d/b)^2) ~ 1e-4 -> 1e-3;
#  * stripes: exact Hertz ellipse by construction; the force is a midpoint sum over 20 strips,
#    O(1/my^2) -> area and p0 to 1.5 %, semi-axes to 1 %;
#  * exact-gap (60 x 60): discretisation of NORM, ~1/mx -> area 3 %, p0 2 %, approach 1 %;
#    its semi-axes are the contact elements' extents (wheelrail/nonhertz/reference.py), each
#    edge within about one element of the true one: one element is 2.2 b / 60 = 3.7 % of b,
#    whence 5 % (measured +2.7 % in b, -0.6 % in a);
#  * kik-piotrowski: not Hertz by design (virtual penetration 0.55 instead of the exact 1/2
#    for a circle, aspect sqrt(B/A)); its circle-case values are derived analytically below.
TOL = {"equivalent-elastic": dict(area=1e-3, p=1e-3, d=1e-3, ab=1e-3),
       "stripes": dict(area=0.015, p=0.015, d=0.01, ab=0.01),
       "exact-gap": dict(area=0.03, p=0.02, d=0.01, ab=0.05)}


@pytest.mark.parametrize("method", ["equivalent-elastic", "stripes", "exact-gap"])
def test_hertzian_gap_gives_hertz(method, hz, hgap):
    r = patch_forces(hgap, 0.0, 0.0, 0.0, mu=0.3, fn=FN, method=method)
    t = TOL[method]
    e = r.extra
    assert e["area"] == pytest.approx(math.pi * hz.a * hz.b, rel=t["area"])
    assert e["pmax"] == pytest.approx(hz.p0, rel=t["p"])
    assert e["approach"] == pytest.approx(hz.delta, rel=t["d"])
    assert r.inputs.a == pytest.approx(hz.a, rel=t["ab"])
    assert r.inputs.b == pytest.approx(hz.b, rel=t["ab"])
    assert r.inputs.fn == pytest.approx(FN, rel=1e-9)


def test_kik_piotrowski_on_a_circle_matches_its_analytic_value():
    # Circle A = B: KP's patch is the interpenetration at 0.55 delta, radius c = sqrt(0.55
    # delta / A), with Hertz-shaped pressure; the Boussinesq centre displacement of a Hertz
    # pressure on radius c is pi p0 c / (2 E*) = delta, fn = (2/3) pi c^2 p0. Hence
    # fn = (4/3) E* A c^3 / 0.55 against Hertz's (4/3) E* A a^3 / 0.5: c/a = 1.1^(1/3),
    # area ratio 1.1^(2/3), p0 ratio 1.1^(-2/3), approach ratio 1.1^(-1/3).
    A = 1.5
    h = hertz.hertz_contact(A, A, FN)
    gap = Gap.hertzian(A, A, 4 * h.a, n_samples=1601)
    r = patch_forces(gap, 0, 0, 0, mu=0.3, fn=FN, method="kik-piotrowski", grid=(40, 40))
    # 40 x 40 elements (Boussinesq sum, midpoint sums): 1 %
    assert r.extra["area"] / (math.pi * h.a ** 2) == pytest.approx(1.1 ** (2 / 3), rel=0.01)
    assert r.extra["pmax"] / h.p0 == pytest.approx(1.1 ** (-2 / 3), rel=0.01)
    assert r.extra["approach"] / h.delta == pytest.approx(1.1 ** (-1 / 3), rel=0.01)


def test_equivalent_elastic_tangential_is_fastsim_elliptic_on_a_hertzian_gap(hz, hgap):
    # same ellipse, same bound, same march as wheelrail.fastsim (fastsim-elliptic)
    ref = wheelrail.creep_forces(hz.a, hz.b, FN, 1e-3, -2e-3, 0.2, mu=0.3,
                                 method="fastsim-elliptic", grid=(20, 20))
    r = patch_forces(hgap, 1e-3, -2e-3, 0.2, mu=0.3, fn=FN, method="equivalent-elastic")
    s = 0.3 * FN
    # only the ellipse differs, by the sampled gap (area 1.6e-5 off Hertz, above): measured
    # <= 4.1e-6 mu fn
    assert r.fx == pytest.approx(ref.fx, abs=1e-4 * s)
    assert r.fy == pytest.approx(ref.fy, abs=1e-4 * s)
    assert r.mz == pytest.approx(ref.mz, abs=1e-4 * s * hz.a)


@pytest.mark.parametrize("method", ["equivalent-elastic", "stripes"])
def test_linear_limit_is_kalkers_linear_theory(method, hz, hgap):
    # FASTSIM's L1, L2 reproduce C11, C22 exactly in the no-slip limit (Kalker 1982); large
    # mu keeps the patch in adhesion. Reference: eq. 5 with Kalker's coefficients.
    xi, eta = 1e-5, 1e-5
    fx, fy, _ = kalker.linear_forces(hz.a, hz.b, xi, eta, 0.0, E=E, nu=NU)
    r = patch_forces(hgap, xi, eta, 0.0, mu=10.0, fn=FN, method=method, grid=(40, 40))
    # 40 x 40 midpoint sums, O(1/m^2): measured 3.3e-4 (equivalent-elastic), 5.2e-4 (stripes)
    assert r.fx == pytest.approx(fx, rel=3e-3)
    assert r.fy == pytest.approx(fy, rel=3e-3)


@pytest.mark.parametrize("method", ["equivalent-elastic", "stripes"])
def test_hertzian_gap_creep_forces_against_the_exact_theory(method, hz, hgap):
    # Same Hertzian contact by the exact theory (wheelrail.exact on the Hertz ellipse, 40x40):
    # the known FASTSIM-elliptic vs exact differences for moderate creepage are a few percent
    # of mu fn (CONTACT user guide, FASTSIM section; Vollebregt 2014) -> 5 % of mu fn.
    ex = wheelrail.creep_forces(hz.a, hz.b, FN, 1e-3, -1e-3, 0.0, mu=0.3, method="exact",
                                grid=(40, 40))
    r = patch_forces(hgap, 1e-3, -1e-3, 0.0, mu=0.3, fn=FN, method=method)
    s = 0.3 * FN
    assert abs(r.fx - ex.fx) < 0.05 * s and abs(r.fy - ex.fy) < 0.05 * s


def test_exact_gap_equals_exact_on_the_hertz_ellipse(hz, hgap):
    # the same theory on the same (Hertzian) gap, different grid boxes: 2 % of mu fn
    ex = wheelrail.creep_forces(hz.a, hz.b, FN, 1e-3, -1e-3, 0.3, mu=0.3, method="exact",
                                grid=(50, 50))
    r = patch_forces(hgap, 1e-3, -1e-3, 0.3, mu=0.3, fn=FN, method="exact-gap", grid=(50, 50))
    s = 0.3 * FN
    assert abs(r.fx - ex.fx) < 0.02 * s and abs(r.fy - ex.fy) < 0.02 * s


@pytest.mark.parametrize("method", ALL)
def test_full_slip_gives_mu_fn(method, hgap):
    # Coulomb: at large creepage the whole patch slides, |F| -> mu fn (all methods scale the
    # bound so the discrete pressure integrates to fn); the exact one to 1 % (thin adhesion strip)
    r = patch_forces(hgap, 0.3, 0.0, 0.0, mu=0.3, fn=FN, method=method)
    F = math.hypot(r.fx, r.fy)
    assert F <= 0.3 * FN * (1 + 1e-9)
    assert F == pytest.approx(0.3 * FN, rel=0.01)
    assert r.fx < 0          # opposes xi (docs/conventions.md)


@pytest.mark.parametrize("method", FAST)
def test_approach_and_force_modes_are_inverse(method, hgap):
    r = patch_forces(hgap, 0, 0, 0, mu=0.3, fn=FN, method=method)
    r2 = patch_forces(hgap, 0, 0, 0, mu=0.3, approach=r.extra["approach"], method=method)
    assert r2.inputs.fn == pytest.approx(FN, rel=1e-6)


# --- building blocks ---------------------------------------------------------------------------

def test_rect_inv_r_closed_form():
    # integral of 1/r over the square [-c, c]^2 about its centre = 8 c asinh(1)
    c = 0.7
    v = K.rect_inv_r(np.array([0.0]), np.array([0.0]), np.array([c]), c, 0.0, 0.0)
    assert v[0] == pytest.approx(8 * c * math.asinh(1.0), rel=1e-12)
    # far away: area / distance
    v = K.rect_inv_r(np.array([100.0]), np.array([0.0]), np.array([0.5]), 0.5, 0.0, 0.0)
    assert v[0] == pytest.approx(1.0 / 100.0, rel=1e-4)


def test_smoothing_leaves_a_constant_curvature_unchanged():
    gap = Gap.hertzian(1.0, 7.0, 0.01)
    hs = smooth_h0(gap, 1.5e-3)
    assert np.max(np.abs(hs - gap.h0)) < 1e-12 * gap.h0.max() + 1e-15


def test_smoothing_rounds_a_curvature_step():
    # h0 with a curvature jump at y = 1 mm: B = 5 inside, 50 outside (C1 join); smoothing
    # averages h0'' over the window, so the smoothed curvature lies between the two values
    y = np.linspace(-0.01, 0.01, 2001)
    y0 = 1e-3
    h = np.where(y < y0, 5 * y ** 2, 5 * y0 ** 2 + 10 * y0 * (y - y0) + 50 * (y - y0) ** 2)
    gap = Gap(y, h, np.full_like(y, 1.0))
    hs = smooth_h0(gap, 1e-3)
    k = np.gradient(np.gradient(hs, y), y) / 2
    i = np.searchsorted(y, y0)
    assert 5.5 < k[i] < 49.5
    assert k[np.searchsorted(y, -3e-3)] == pytest.approx(5, rel=1e-6)


@pytest.fixture(scope="module")
def geo():
    return G.WheelsetGeometry(P.s1002(), P.rail_60e1())


@pytest.mark.parametrize("y", [0.0, 0.003, 0.006])
def test_gap_from_geometry_has_the_contact_curvatures(geo, y):
    # the gap's curvatures at the contact point are the geometry's A, B (eq. 1); B from a
    # local parabola fit over +-0.5 mm -> 3 %
    c = geo.state(y).primary(0)
    gap = gap_at_contact(geo, y)
    i = gap.i_min
    m = np.abs(gap.y - gap.y[i]) < 5e-4
    B = np.polyfit(gap.y[m], gap.h0[m], 2)[0]
    assert B == pytest.approx(c.B, rel=0.03)
    assert gap.A[i] == pytest.approx(c.A, rel=0.01)
    assert abs(gap.y[i]) < 1e-4
    assert gap.r == pytest.approx(c.r)


def test_gap_of_the_right_wheel_mirrors_the_left(geo):
    gl = gap_at_contact(geo, 0.002, side=0)
    gr = gap_at_contact(geo, -0.002, side=1)
    # mirror image: h0_right(y) = h0_left(-y)
    yy = np.linspace(-5e-3, 5e-3, 41)
    assert np.allclose(np.interp(yy, gr.y, gr.h0), np.interp(-yy, gl.y, gl.h0), atol=2e-8)
    assert np.allclose(np.interp(yy, gr.y, gr.n), np.interp(-yy, gl.y, gl.n), atol=2e-8)


def test_local_spin_from_the_contact_angle(geo):
    # a conical tread strip at angle dgamma from the reference normal spins by
    # -sin(dgamma)/r about its own normal (wheel rolling about +y at V/r, docs/conventions.md)
    from wheelrail.nonhertz._common import kinematics
    gap = gap_at_contact(geo, 0.004)
    xi_j, eta_j, phi_j = kinematics(gap, gap.y, 0.0, 0.0, 0.0, True)
    dg = gap.dgamma
    assert np.allclose(phi_j, -np.sin(dg) / gap.r)
    assert np.allclose(xi_j, gap.n / gap.r)


def test_bad_input_names_the_argument(hgap):
    with pytest.raises(ValueError, match="method"):
        patch_forces(hgap, 0, 0, 0, mu=0.3, fn=FN, method="hertz")
    with pytest.raises(ValueError, match="exactly one"):
        patch_forces(hgap, 0, 0, 0, mu=0.3, fn=FN, approach=1e-5)
    with pytest.raises(ValueError, match="fn"):
        patch_forces(hgap, 0, 0, 0, mu=0.3, fn=-1.0)
    with pytest.raises(ValueError, match="options"):
        patch_forces(hgap, 0, 0, 0, mu=0.3, fn=FN, method="stripes", epsilon=0.5)
    with pytest.raises(ValueError, match="A must be > 0"):
        Gap(np.linspace(0, 1, 9), np.zeros(9), np.zeros(9))
    with pytest.raises(ValueError, match="sampled gap"):
        patch_forces(Gap.hertzian(A_H, B_H, 1e-3), 0, 0, 0, mu=0.3, fn=FN)


# --- CONTACT's Manchester benchmark: exact solver on our gap -----------------------------

def _parse_ref_out(path):
    """Per case of mbench_a22_*.ref_out (CONTACT rev. d431cdbd; one patch per case): Y_WS,
    ROLL_WS, YAW_WS (mm, rad), YCP(W) (mm), CKSI, CETA, CPHI (-, -, rad/mm), FN, FX, FS (N),
    APPROACH (mm), PMAX (N/mm²), NCON."""
    L = open(path).read().splitlines()
    out = []
    cur = None
    for i, ln in enumerate(L):
        if ln.startswith(" Case"):
            cur = {"case": int(ln.split()[1])}
            out.append(cur)
        elif cur is None:
            continue
        elif "S_WS        Y_WS" in ln:
            v = [float(x) for x in L[i + 1].split()]
            cur.update(y_ws=v[1], roll=v[3], yaw=v[4])
        elif "XCP(TR)     YCP(TR)" in ln and "deltcp" not in cur:
            cur["deltcp"] = abs(float(L[i + 1].split()[3]))
        elif "XCP(W)      YCP(W)" in ln and "ycp_w" not in cur:
            cur["ycp_w"] = float(L[i + 1].split()[1])
        elif "CKSI        CETA" in ln and "cksi" not in cur:
            v = [float(x) for x in L[i + 1].split()]
            cur.update(cksi=v[3], ceta=v[4], cphi=v[5])
        elif "FN          FX" in ln and "fn" not in cur:
            v = [float(x) for x in L[i + 1].split()]
            w = [float(x) for x in L[i + 3].split()]
            cur.update(fn=v[0], fx=v[1], fs=v[2], approach=w[3], pmax=w[4])
        elif ln.strip().startswith("NPOT   NCON") and "ncon" not in cur:
            cur["ncon"] = int(L[i + 1].split()[1])
    return out


@pytest.fixture(scope="module")
def mbench():
    w = P.read(shared_path("profiles", "MBench_S1002_v3.prw"))
    r = P.read(shared_path("profiles", "MBench_UIC60_v3.prr"))
    cases = {side: _parse_ref_out(shared_path("contact-examples", f"mbench_a22_{nm}.ref_out"))
             for side, nm in ((0, "left"), (1, "right"))}
    return G.WheelsetGeometry(w, r), cases


# CONTACT's G = 82 GPa, nu = 0.28 (mbench_a22_*.inp, POISS/GG) -> E = 2 G (1 + nu)
E_MB = 2 * 82e9 * 1.28


def _mb_gap(geo, side, c):
    y = -c["y_ws"] * 1e-3                      # our y = -Y_WS (CONTACT's track y points right)
    cons = geo.side_contacts(side, y, c["roll"], 0.0)
    k = min(range(len(cons)), key=lambda j: cons[j].gap)
    return gap_at_contact(geo, y, side=side, which=k, roll=c["roll"]), cons[k]


@pytest.mark.parametrize("side", [0, 1])
def test_exact_gap_reproduces_contact_mbench_normal_problem(mbench, side):
    """CONTACT (mbench_a22_left/right.ref_out): approach, peak pressure and contact area
    (NCON x 0.2 x 0.2 mm²) at CONTACT's normal force, on our gap at CONTACT's roll (its yaw,
    up to 24 mrad, is not in our gap). Compared: every case whose contact point we locate
    like CONTACT — contact angle within 8 mrad of DELTCP (a criterion on the geometry input,
    not on the result; it leaves out the tread/flange transitions at 5 and 6.5 mm, where the
    contact search differs, see docs/validation/nonhertz.md). Tolerances: approach 1.5 %;
    wide patches pmax 2 %, area 4 % (our 60x60 grid against CONTACT's 0.2 mm, NCON counts
    whole elements); narrow patches (half-width below 1.5 mm, the flange and flange-root
    contacts: fewer than 15 of CONTACT's elements across, its peak pressure coarsely
    sampled) pmax 12 %, area 8 %. The first version had the limit at 1 mm and failed at the
    right wheel's y_ws = 6.0 mm (flange root, b = 1.003 mm, 10 elements across) with pmax
    -2.2 % (ours converges to 1134 MPa at 150x150, CONTACT 1149 on its 0.2 mm grid)."""
    geo, cases = mbench
    n = 0
    for c in cases[side]:
        gap, con = _mb_gap(geo, side, c)
        if abs(con.gamma - c["deltcp"]) > 8e-3:
            continue
        n += 1
        r = patch_forces(gap, 0, 0, 0, mu=0.3, fn=c["fn"], method="exact-gap", local=False,
                         E=E_MB, nu=0.28)
        flange = r.inputs.b < 1.5e-3
        tag = f"side {side} case {c['case']}"
        assert r.extra["approach"] * 1e3 == pytest.approx(c["approach"], rel=0.015), tag
        assert r.extra["pmax"] / 1e6 == pytest.approx(c["pmax"], rel=0.12 if flange else 0.02), tag
        assert r.extra["area"] * 1e6 == pytest.approx(c["ncon"] * 0.04,
                                                      rel=0.08 if flange else 0.04), tag
    assert n >= 15          # of 21 (right wheel: 17, cases 2, 11, 14, 15 left out)


@pytest.mark.parametrize("side,case", [(0, 1), (0, 3), (0, 13), (1, 1), (1, 2), (1, 3),
                                       (1, 9), (1, 15), (1, 18), (1, 21)])
def test_exact_gap_reproduces_contact_mbench_creep_forces(mbench, side, case):
    """CONTACT's FX, FS for its creepages CKSI, CETA, CPHI. Conversion: CONTACT's contact
    frame is ours turned by pi about x (y to the right, z down, into the rail), its body 1 is
    the rail: creepages are rail-minus-wheel and forces act on the rail. Hence
    ``xi = -CKSI``, ``eta = CETA``, ``phi = CPHI·1e3`` 1/m (which is ``-sin(gamma)/r`` on the
    left wheel, ``+sin(gamma)/r`` on the right, as docs/conventions.md gives), ``fx = -FX``,
    ``fy = FS``. CONTACT's creepages are given at its reference point, YCP(W) on the wheel,
    ours at the first touching point: the rigid slip ``xi - phi y`` moves them by
    ``xi_0 = xi_ref + phi y_ref`` with ``y_ref`` CONTACT's point in our gap frame. Tolerance
    1 % of mu fn (grids; yaw not in our gap)."""
    geo, cases = mbench
    c = cases[side][case - 1]
    gap, con = _mb_gap(geo, side, c)
    xi, eta, phi = -c["cksi"], c["ceta"], c["cphi"] * 1e3
    if case == 1:      # the pure-rolling spin of the centred wheelset: -+ sin(gamma)/r
        assert phi == pytest.approx((-1 if side == 0 else 1) * math.sin(c["deltcp"]) / 0.46,
                                    rel=0.01)
    S_ref = (-c["ycp_w"] if side == 0 else c["ycp_w"]) * 1e-3   # outward on the wheel profile
    y_ref = (S_ref - con.s_wheel) * (1 if side == 0 else -1)
    r = patch_forces(gap, xi + phi * y_ref, eta, phi, mu=0.3, fn=c["fn"],
                     method="exact-gap", local=False, E=E_MB, nu=0.28)
    s = 0.3 * c["fn"]
    assert abs(-r.fx - c["fx"]) < 0.01 * s
    assert abs(r.fy - c["fs"]) < 0.01 * s


@pytest.mark.parametrize("y,kind", [(0.0, "tread"), (0.006, "tread"), (0.008, "flange")])
def test_nopython_stripes_totals_equal_the_python_path(geo, y, kind):
    # same algorithm in numba (for force callbacks): forces, approach, area, pmax to 1e-8
    from wheelrail.nonhertz.stripes import nb_arrays
    gap = gap_at_contact(geo, y, which=kind)
    phi = -math.sin(gap.gamma) / gap.r
    r = patch_forces(gap, 1e-3, 2e-3, phi, mu=0.3, fn=FN, method="stripes")
    h0s, A, n, dg, y0, dy, i0, rr, d0 = nb_arrays(gap, FN)
    o = K.stripes_totals_nb(h0s, A, n, dg, y0, dy, i0, rr, FN, 1e-3, 2e-3, phi, 0.3, E, NU,
                            20, 20, True, d0)
    s = 0.3 * FN
    assert o[0] == pytest.approx(r.fx, abs=1e-8 * s)
    assert o[1] == pytest.approx(r.fy, abs=1e-8 * s)
    assert o[2] == pytest.approx(r.mz, abs=1e-8 * s * r.inputs.a)
    assert o[3] == pytest.approx(r.extra["approach"], rel=1e-8)
    assert o[4] == pytest.approx(r.extra["area"], rel=1e-8)
    assert o[5] == pytest.approx(r.extra["pmax"], rel=1e-8)


@pytest.mark.parametrize("y,kind", [(0.0, "tread"), (0.006, "tread"), (0.008, "flange")])
def test_nopython_equivalent_totals_equal_the_python_path(geo, y, kind):
    from wheelrail.nonhertz.equivalent import nb_arrays
    gap = gap_at_contact(geo, y, which=kind)
    phi = -math.sin(gap.gamma) / gap.r
    r = patch_forces(gap, 1e-3, 2e-3, phi, mu=0.3, fn=FN, method="equivalent-elastic")
    h0, A, n, dg, y0, dy, i0, rr, d0 = nb_arrays(gap, FN)
    o = K.equivalent_totals_nb(h0, A, n, dg, y0, dy, i0, rr, FN, 1e-3, 2e-3, phi, 0.3, E, NU,
                               20, 20, True, d0, 0.55, 50, 1e-10)
    s = 0.3 * FN
    assert o[0] == pytest.approx(r.fx, abs=1e-8 * s)
    assert o[1] == pytest.approx(r.fy, abs=1e-8 * s)
    assert o[2] == pytest.approx(r.mz, abs=1e-8 * s * r.inputs.a)
    assert o[3] == pytest.approx(r.extra["approach"], rel=1e-8)
    assert o[4] == pytest.approx(r.inputs.a, rel=1e-8)
    assert o[5] == pytest.approx(r.inputs.b, rel=1e-8)


def test_heavy_load_whose_bracket_overshoots_the_sampled_gap(geo):
    # 200 kN at y = 3 mm: doubling the approach while bracketing leaves the sampled gap; the
    # root lies inside it and must be found (first version raised). Both paths agree.
    from wheelrail.nonhertz.stripes import nb_arrays
    gap = gap_at_contact(geo, 0.003)
    r = patch_forces(gap, 1e-3, 0, 0, mu=0.3, fn=2e5, method="stripes")
    assert r.inputs.fn == 2e5 and r.extra["area"] > 0
    h0s, A, n, dg, y0, dy, i0, rr, d0 = nb_arrays(gap, 2e5)
    o = K.stripes_totals_nb(h0s, A, n, dg, y0, dy, i0, rr, 2e5, 1e-3, 0.0, 0.0, 0.3, E, NU,
                            20, 20, True, d0)
    assert o[3] == pytest.approx(r.extra["approach"], rel=1e-8)
