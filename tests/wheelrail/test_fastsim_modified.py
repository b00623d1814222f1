"""Modified FASTSIM (elliptic bound, blended flexibilities) and FASTSIM's second-order slip
march: the linear limit, full sliding, symmetry, CONTACT's published outputs, grid order."""
import math
import pathlib

import numpy as np
import pytest

from wheelrail import creep_forces
from wheelrail import _fastsim_kernels as fk

A, B, FN, MU, E, NU = 0.006, 0.008, 1.0e5, 0.3, 2.1e11, 0.28
G = E / (2 * (1 + NU))
SHARED = pathlib.Path(__file__).resolve().parents[3] / "shared" / "contact-examples"


@pytest.mark.parametrize("case,comp", [((1e-7, 0, 0), "fx"), ((0, 1e-7, 0), "fy"),
                                       ((0, 0, 1e-6), "fy")])
def test_small_creepage_is_the_linear_theory(case, comp):
    # the blending weight grows from 0 with the creepage (Vollebregt & Voltr 2023): at 1e-7
    # (5e-5 of saturation) Kalker's three flexibilities remain, so the linear theory (eq. 5)
    # holds to FASTSIM's grid error (1.25e-3 at 20x20, 3.1e-4 at 40x40, test_fastsim.py)
    r = creep_forces(A, B, FN, *case, mu=MU, method="fastsim-modified", grid=(40, 40))
    lin = creep_forces(A, B, FN, *case, mu=MU, method="linear")
    assert getattr(r, comp) / getattr(lin, comp) - 1.0 == pytest.approx(0.0, abs=1e-3)


def test_blending_weights():
    # w = min(1, f/3), f = |creepage| / |full-sliding creepage of the linear theory|
    L = np.array(fk.flexibilities(A, B, G, NU))
    assert np.allclose(fk.blended_flexibilities(A, B, FN, 0.0, 0.0, 0.0, MU, G, NU), L)
    c11, c22, _ = fk.cij3(A / B, NU)
    xc, ec = MU * FN / (G * A * B * c11), MU * FN / (G * A * B * c22)
    xi = 3.0 * math.hypot(xc, ec)                     # f = 3: one combined flexibility
    Lb = fk.blended_flexibilities(A, B, FN, xi, 0.0, 0.0, MU, G, NU)
    assert Lb[0] == pytest.approx(Lb[1], rel=1e-14) and Lb[1] == pytest.approx(Lb[2], rel=1e-14)
    assert Lb[0] == pytest.approx(L[0], rel=1e-14)   # pure xi: L_c = L1
    half = fk.blended_flexibilities(A, B, FN, 0.0, 1.5 * math.hypot(xc, ec), 0.0, MU, G, NU)
    assert half[0] == pytest.approx(0.5 * L[0] + 0.5 * L[1], rel=1e-14)


@pytest.mark.parametrize("direction", [0.0, 0.7, 2.0, 3.5])
def test_full_sliding_opposes_the_rigid_slip(direction):
    # Coulomb: |F| = mu fn against the slip. With one combined flexibility at large creepage
    # the modified method meets it (three flexibilities do not: fastsim.py's module doc)
    xi, eta = 0.5 * math.cos(direction), 0.5 * math.sin(direction)
    r = creep_forces(A, B, FN, xi, eta, 0.0, mu=MU, method="fastsim-modified", grid=(40, 40))
    assert 0.998 < math.hypot(r.fx, r.fy) / (MU * FN) <= 1 + 1e-12
    ang = math.atan2(-r.fy, -r.fx)
    assert abs(math.remainder(ang - direction, 2 * math.pi)) < 2e-3


def test_symmetries():
    # docs/conventions.md: reversing all creepages reverses all forces; mirroring in y
    # (eta, phi -> -eta, -phi) keeps fx and reverses fy, mz
    c = (2e-3, -1.5e-3, 0.8)
    r = creep_forces(A, B, FN, *c, mu=MU, method="fastsim-modified", grid=(20, 20))
    m = creep_forces(A, B, FN, -c[0], -c[1], -c[2], mu=MU, method="fastsim-modified", grid=(20, 20))
    y = creep_forces(A, B, FN, c[0], -c[1], -c[2], mu=MU, method="fastsim-modified", grid=(20, 20))
    s = MU * FN
    assert abs(r.fx + m.fx) < 1e-12 * s and abs(r.fy + m.fy) < 1e-12 * s
    assert abs(r.mz + m.mz) < 1e-12 * s * A
    assert abs(r.fx - y.fx) < 1e-12 * s and abs(r.fy + y.fy) < 1e-12 * s
    assert abs(r.mz + y.mz) < 1e-12 * s * A


def _contact_fastsim_cases():
    """(Fy / mu fn, Mz N·mm) of CONTACT's fastsim.ref_out, in the order of fastsim.inp."""
    text = (SHARED / "fastsim.ref_out").read_text().splitlines()
    mz = [float(text[i + 1].split()[3]) for i, ln in enumerate(text) if ln.split()[:2] == ["FN", "FX"]]
    fy = [float(text[i + 1].split()[2]) for i, ln in enumerate(text)
          if ln.split()[:2] == ["FN/G", "FX/FSTAT/FN"]]
    return list(zip(fy, mz))


@pytest.mark.skipif(not (SHARED / "fastsim.ref_out").exists(),
                    reason="CONTACT examples (../shared/contact-examples) not present")
@pytest.mark.parametrize("method,opts,coarse,fine", [
    ("fastsim-modified", {}, 2, 5),                        # M=3, B=2: elliptic bound
    ("fastsim", {"flexibility": "blended", "march": "second-order"}, 1, 4),   # M=3, B=3
])
def test_grid_limit_equals_contacts_fastsim(method, opts, coarse, fine):
    # CONTACT's FASTSIM (M=3: Kalker's three flexibilities blended as Vollebregt & Voltr 2023;
    # fastsim.inp: a = 8 mm, b = 4 mm, fn = 82 kN, G = 82 GPa, nu = 0.28, mu = 0.3, eta =
    # -6.25e-4, phi = 6.25e-4 rad/mm) on 40 and 200 elements along 2a. Its march is implicit
    # Euler, first order in dx: extrapolated, f = f200 + (f200 - f40) * 0.08/(0.4 - 0.08). Our
    # march at 200x200 is within 3e-4 mu fn / 0.1 % of its own grid limit. Printed digits:
    # 4 for Fy / mu fn and Mz, so the limit is known to about 2e-4 and 0.05 %.
    cases = _contact_fastsim_cases()
    (fy40, mz40), (fy200, mz200) = cases[coarse], cases[fine]
    fy = fy200 + (fy200 - fy40) * 0.25
    mz = mz200 + (mz200 - mz40) * 0.25
    Gc = 82e9
    r = creep_forces(8e-3, 4e-3, 82e3, 0.0, -6.25e-4, 0.625, mu=0.3, E=2 * Gc * 1.28, nu=0.28,
                     method=method, grid=(200, 200), **opts)
    assert r.fy / (0.3 * 82e3) == pytest.approx(fy, abs=1e-3)
    assert r.mz * 1e3 == pytest.approx(mz, rel=3e-3)
    # and CONTACT's own 200-element result is off its limit by more than ours: first order
    assert abs(fy200 - fy) > abs(r.fy / (0.3 * 82e3) - fy)


@pytest.mark.parametrize("ab,xi,eta,phi", [(4.0, 4e-3, 0.0, 4.0), (0.25, 4e-3, 0.0, 2.0),
                                           (1.0, 1e-3, 1e-3, 1.0)])
def test_slip_march_is_second_order(ab, xi, eta, phi):
    # Spin and large creepage: most of the patch slips and the traction turns along each
    # strip. Kalker's radial projection (march="projection") is first order there: observed
    # order over 20 -> 40 -> 80 against 1280x1280 below 1.3; march="second-order"
    # (_fastsim_kernels._advance) above 1.8 with the parabolic bound (measured 1.9-2.3; with
    # the elliptic bound 1.2-2, its square-root edge) and its 40x40 error below 5e-3 mu fn.
    c = 5e-3
    a, b = c * math.sqrt(ab), c / math.sqrt(ab)
    order = {}
    for march in ("projection", "second-order"):
        f = {}
        for n in (20, 40, 80, 1280):
            r = creep_forces(a, b, 6e4, xi, eta, phi, mu=MU, method="fastsim", grid=(n, n),
                             march=march)
            f[n] = np.array([r.fx, r.fy, r.mz / c]) / (MU * 6e4)
        e = {n: np.abs(f[n] - f[1280]).max() for n in (20, 40, 80)}
        order[march] = math.log2(e[20] / e[80]) / 2
        assert r.slip_fraction > 0.25
    assert e[40] < 5e-3
    assert order["second-order"] > 1.8 and order["projection"] < 1.3, order


@pytest.mark.skipif(not (SHARED / "fastsim.ref_out").exists(),
                    reason="CONTACT examples (../shared/contact-examples) not present")
def test_restated_contact_discretisation_reproduces_its_outputs():
    # tests/wheelrail/_contact_fastsim.py restates CONTACT's FASTSIM discretisation; on the
    # four FASTSIM runs of fastsim.inp (40 and 200 elements along 2a, parabolic and elliptic
    # bound) it gives CONTACT's printed Fy / (mu fn) and Mz to their 4 digits. This is what
    # docs/validation/contact.md uses to attribute the difference of the two FASTSIMs.
    from tests.wheelrail._contact_fastsim import contact_fastsim
    cases = _contact_fastsim_cases()
    for idx, bound, n in ((1, 0, 40), (4, 0, 200), (2, 1, 40), (5, 1, 200)):
        fx, fy, mz = contact_fastsim(8e-3, 4e-3, 82e3, 0.0, -6.25e-4, 0.625, 0.3, 82e9, 0.28,
                                     n, bound, True)
        assert fy / (0.3 * 82e3) == pytest.approx(cases[idx][0], abs=6e-5)
        assert mz * 1e3 == pytest.approx(cases[idx][1], rel=6e-4)


def test_kernel_codes_are_the_named_options():
    # the force callback calls the kernel with FASTSIM_MODIFIED_CODES; the library names them
    from wheelrail import fastsim
    from wheelrail.kernels import FASTSIM_MODIFIED_CODES

    assert (fastsim._BOUND["elliptic"], fastsim._flex_code("blended"),
            fastsim._march_code("second-order")) == FASTSIM_MODIFIED_CODES
