"""Every unstable root of the linearised model, real (divergence) or oscillatory (hunting):
sim.stability.classify_roots / unstable_roots / linear_critical_speed.

References:
- Free wheelset (no suspension), Kalker's linear creep, the textbook linear model (Wickens
  1965; Knothe & Stichel, Rail Vehicle Dynamics, ch. on the single wheelset):
      m y''   = -2 f22 (y'/V - psi)
      I psi'' = -2 f11 (l0^2 psi'/V + l0 lambda y / r0)
  Its characteristic polynomial is
      P(s) = (m s^2 + 2 f22 s / V) (I s^2 + 2 f11 l0^2 s / V) + 4 f11 f22 l0 lambda / r0.
  For lambda < 0, P(0) = 4 f11 f22 l0 lambda / r0 < 0 while P(s) -> +inf for s -> +inf (leading
  coefficient m I > 0): by the intermediate value theorem P has a REAL POSITIVE root, a static
  divergence. For lambda > 0 every term of P is positive for s >= 0: no real root s >= 0.
  In the limit of large creep coefficients P / (4 f11 f22) -> l0^2 s^2 / V^2 + l0 lambda / r0,
  the kinematic equations y'' = -(V^2 lambda / (r0 l0)) y: s = +-V sqrt(-lambda / (r0 l0)) for
  lambda < 0 (real), s = +-i V sqrt(lambda / (r0 l0)) (Klingel, eq. 12 of the reference study)
  for lambda > 0. The roots of P (numpy.roots, from the polynomial's coefficients) are the
  independent route to the eigenvalues of the state matrix the classifier is given.
- The shipped worn-profile scene study_0.40: its local conicity about the centre is negative
  (the table's rolling-radius difference, fitted over |y| <= 0.5 mm: lambda = -0.034), so its
  linearisation about the centred run has real positive roots; the reference is the
  eigenvalues (numpy.linalg.eigvals) of the same transition matrix (mjd_transitionFD).
"""
from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from sim import scenario, stability

SC = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios"

# a free wheelset of typical size: the statements above hold for any positive values
M, I_Z, F11, F22, R0, L0 = 1500.0, 700.0, 1.0e7, 1.0e7, 0.46, 0.75


def _free_wheelset(lam, V, scale=1.0):
    """State matrix (y, psi, y', psi') and characteristic polynomial of the free wheelset."""
    f11, f22 = F11 * scale, F22 * scale
    a, b = 2 * f22 / V, 2 * f11 * L0 ** 2 / V
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 2], A[2, 1] = -a / M, 2 * f22 / M
    A[3, 3], A[3, 0] = -b / I_Z, -2 * f11 * L0 * lam / (R0 * I_Z)
    P = np.polymul([M, a, 0.0], [I_Z, b, 0.0])
    P[-1] += 4 * f11 * f22 * L0 * lam / R0
    return A, P


def _scan(s, v=90.0):
    s = np.asarray(s, complex)
    return {"speed_kmh": v, "s": s, "kind": np.array(["wheelsets"] * s.size),
            "wheelset_share": np.ones(s.size), "dt": None}


@pytest.mark.parametrize("scale", [1.0, 1.0e3])
def test_free_wheelset_with_negative_conicity_diverges(scale):
    lam, V = -0.034, 25.0
    A, P = _free_wheelset(lam, V, scale)
    assert np.polyval(P, 0.0) < 0.0            # the analytic condition for a real positive root
    roots = np.roots(P)
    real_pos = max(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0)
    un = stability.unstable_roots(_scan(np.linalg.eigvals(A)))
    assert [r["instability"] for r in un] == ["divergence"]
    assert un[0]["freq_hz"] == 0.0
    assert un[0]["re_per_s"] == pytest.approx(real_pos, rel=1e-9)
    if scale > 1.0:                            # large creep coefficients: the kinematic root
        assert un[0]["re_per_s"] == pytest.approx(V * math.sqrt(-lam / (R0 * L0)), rel=1e-3)


def test_free_wheelset_with_positive_conicity_hunts_and_does_not_diverge():
    # lambda > 0: no real root s >= 0 (P > 0 there); the unstable root is the kinematic
    # oscillation near Klingel's frequency V sqrt(lambda / (r0 l0)) / (2 pi) (1.249 Hz here):
    # the unsuspended wheelset hunts at every speed (Wickens 1965).
    lam, V = 0.034, 25.0
    A, P = _free_wheelset(lam, V)
    assert not any(abs(r.imag) < 1e-9 and r.real >= 0 for r in np.roots(P))
    un = stability.unstable_roots(_scan(np.linalg.eigvals(A)))
    assert [r["instability"] for r in un] == ["hunting"]
    f_kl = V * math.sqrt(lam / (R0 * L0)) / (2 * math.pi)
    assert un[0]["freq_hz"] == pytest.approx(f_kl, rel=0.01)
    ref = max(r.real for r in np.roots(P))
    assert un[0]["re_per_s"] == pytest.approx(ref, rel=1e-9)


def test_neutral_roots_are_not_instabilities_but_every_other_positive_root_is():
    # the rigid-body roots of the two-axle scenes measure |s| <= 1.4e-3 1/s (doc of
    # classify_roots; +-1.33e-3 at 180 km/h on study_0.40): inside the neutral band. A slow real
    # root of +0.01 1/s, an oscillation below the 0.3 Hz of the hunting search (0.1 Hz), one
    # above its 15 Hz (20 Hz) and a barely unstable one (+0.001 1/s at 1.16 Hz, the cone 0.4's
    # carbody mode at 50 km/h: the band is for real roots only) all count.
    s = [2e-4 + 0j, -3e-5 + 0j, 1e-5 + 1.3e-3j, 1e-5 - 1.3e-3j, 1.33e-3 + 0j, -1.34e-3 + 0j,
         0.01 + 0j, 0.05 + 2j * math.pi * 0.1, 0.05 - 2j * math.pi * 0.1, 0.2 + 2j * math.pi * 20.0,
         0.2 - 2j * math.pi * 20.0, 1e-3 + 2j * math.pi * 1.16, 1e-3 - 2j * math.pi * 1.16,
         -0.5 + 2j * math.pi * 1.0, -0.5 - 2j * math.pi * 1.0]
    un = stability.unstable_roots(_scan(s))
    got = sorted((r["instability"], round(r["freq_hz"], 6)) for r in un)
    assert got == [("divergence", 0.0), ("hunting", 0.1), ("hunting", 1.16), ("hunting", 20.0)]
    e = _scan(s)
    assert e["s"][stability.max_root(e)].real == pytest.approx(0.2)


def test_root_locus_range_includes_every_unstable_root():
    # the previous fixed -1.5 ... 1.5 1/s hid the cone 0.4's +15.5 1/s at 250 km/h
    lo, hi = stability._locus_ylim({"a": ([10, 250], [-0.2, 15.5]), "b": ([10], [6.9])})
    assert lo == -1.5 and hi > 15.5
    assert stability._locus_ylim({"a": ([10, 20], [-0.3, 0.4])}) == (-1.5, 1.5)   # the crossings region


def test_worn_040_scene_is_unstable_by_divergence_at_every_speed():
    # study_0.40 (worn S1002, 1.07 mm hollow, equivalent conicity 0.40 at 3 mm): local conicity
    # about the centre negative, hence real positive roots of the linearisation (module doc).
    scn = scenario.load(SC / "study_0.40.toml")
    tab = scn.table()
    y, dr = np.asarray(tab.y), np.asarray(tab.delta_r())
    sel = np.abs(y) <= 0.5e-3 + 1e-12
    lam0 = 0.5 * np.polyfit(y[sel], dr[sel], 1)[0]
    assert lam0 < -0.01
    res = stability.linear_critical_speed(scn, v_grid_kmh=[90.0], time_domain=False)
    st = res["stability"]
    assert st["status"] == "unstable at every speed examined"
    assert "divergence" in st["unstable_root_types"]
    assert res["linear_critical_speed_kmh"] is None
    first = res["first_unstable_mode"]
    assert first["instability"] == "divergence" and first["kind"] == "wheelsets"
    # reference: the eigenvalues of the same transition matrix
    A, dt, _ = stability.linearise(stability.linear_scene(scn), 90.0)
    s = np.log(np.linalg.eigvals(A).astype(complex)) / dt
    real = s[np.abs(s.imag) < 1e-9]
    assert real.real.max() > 1.0
    assert first["re_per_s"] == pytest.approx(real.real.max(), rel=1e-9)
    assert first["re_per_s"] == pytest.approx(s.real.max(), rel=1e-9)     # the largest of all
    row = res["eigen_scan"][0]
    n_pos_real = int(np.sum(real.real > stability.RE_NEUTRAL))
    assert sum(r["instability"] == "divergence" for r in row["unstable_roots"]) == n_pos_real >= 2


def test_wheel_rail_label_keeps_the_cone_scene_apart():
    # the study's 0.05 scene is an exact cone (sim.scenes.study_scene), 0.18 / 0.4 profiles
    assert stability._wheel_rail(scenario.load(SC / "study_0.18.toml")) == "profiles"
    assert stability._wheel_rail(scenario.load(SC / "study_0.05.toml")) == "cone"
    assert stability._wheel_rail(scenario.load(SC / "study_cone_0.40.toml")) == "cone"


def test_linearisation_keeps_the_friction_states_in_stick():
    # The element build's friction elements are linear in stick (slope k1 + k2), and linear_scene
    # keeps them: their states are MuJoCo activations, whose forces and rates the passive callback
    # forms. mjd_transitionFD recomputes an activation's perturbation from the actuation stage on
    # and would miss them (zero force change); sim.linearisation differentiates whole steps.
    # Against the time domain of the same smooth scene (Kalker linear, RK4 0.25 ms, 20 s from
    # 0.1 mm, where every element sticks), cone 0.4 at 60 km/h: the least damped root is
    # +0.177 1/s at 1.80 Hz, the wheelsets' motion grows at +0.157 1/s (windowed RMS over the
    # second half, sim.analysis.rms_growth) at 1.88 Hz (measured; a second growing root,
    # +0.028 1/s at 1.36 Hz, mixes in). With mjd_transitionFD's own columns the root is
    # +0.476 1/s at 2.53 Hz. Bounds: 6 % in frequency, 0.03 1/s in rate.
    from sim import analysis, runner
    base = scenario.load(SC / "study_cone_0.40.toml")
    lin = stability.linear_scene(base)
    A, _, sim = stability.linearise(lin, 60.0)
    nv = sim.model.nv
    assert sim.model.na == 24 and np.abs(A[nv:2 * nv, 2 * nv:]).max() > 1.0   # act moves forces
    e = stability.eigen(lin, 60.0)
    s = e["s"][stability.least_damped(e["s"])]
    smooth = base.replace(method="linear", y0_m=1e-4, timestep=2.5e-4, speed_kmh=60.0,
                          duration_s=20.0).validate()
    summ, ser = runner.run(smooth, None, record=False)
    assert summ["status"] == "ok"
    t, y = ser["t"], ser["wheelset_y"][:, 0]
    half = t > t[-1] / 2
    crossings = np.nonzero(np.diff(np.sign(y[half] - y[half].mean())))[0]
    f_td = (len(crossings) - 1) / 2 / (t[half][crossings[-1]] - t[half][crossings[0]])
    assert abs(s.imag) / (2 * np.pi) == pytest.approx(f_td, rel=0.06)
    assert float(s.real) == pytest.approx(analysis.rms_growth(t, y), abs=0.03)
