"""Longer validation runs (``make validate``): study behaviour and time-step convergence."""
from __future__ import annotations

import pathlib

import pytest

from sim import runner, scenario

SC = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios"

pytestmark = pytest.mark.validate


#: the links build with 0.16 m pendulums at RK4 0.25 ms (its loops' timescale needs dt <= 0.5 ms),
#: the model the linear-analysis checks below were measured on (their subject is the analysis, not the suspension: the hanger scaled to 0.16 m)
LINKS_016 = dict(suspension="links", timestep=2.5e-4, **{"params.hanger.length": 0.16,
                                        "params.hanger.inner_length": 0.14 * 0.16 / 0.288,
                                        "params.hanger.eye_radius": 0.031 * 0.16 / 0.288,
                                        "params.hanger.pin_radius": 0.028 * 0.16 / 0.288})


@pytest.mark.parametrize("name, grows", [
    ("study_0.40", True),
    pytest.param("study_0.05", False, marks=pytest.mark.xfail(strict=True, reason=(
        "our vehicle hunts in its body at 0.05 and 90 km/h (the carbody yaw mode, unstable "
        "friction-free in both builds; its hangers roll without loss up to their breakout): "
        "docs/validation/vehicle.md, the study's scenes")))])
def test_study_scenes_at_90_kmh(name, grows):
    # Szeszycki et al. (2024), section 4, Figs. 7 and 8: at 90 km/h from a 3 mm offset the
    # vehicle hunts with growing amplitude at equivalent conicity 0.4 and the motion decays at
    # 0.05 (after about one cycle in the study).
    s, _ = runner.run(scenario.load(SC / f"{name}.toml").replace(duration_s=6.0).validate(), None, record=False)
    assert s["status"] == "ok"
    assert s["stable"] is (not grows)
    assert (s["growth_rate_per_s"] > 0) is grows


def test_linear_critical_speed_matches_time_domain_of_the_same_smooth_model():
    # Two independent routes to the same number: eigenvalues of MuJoCo's finite-difference
    # transition matrix (mjd_transitionFD, semi-implicit Euler 0.1 ms) and bisection on decay in
    # the time domain (RK4 0.25 ms, 20-s runs from 0.3 mm, the "lateral" criterion: wheelsets
    # and carbody), both for the friction-free, Kalker-linear cone-0.4 scene. They must agree
    # within 5 %. Measured (docs/validation/vehicle.md): 25.8 km/h from the eigenvalues,
    # 25.9 km/h in time.
    from sim import stability
    from tests.sim.test_klingel import _kinematic_wavelength
    from wheelrail.analytic import klingel_wavelength
    scn = scenario.load(SC / "study_cone_0.40.toml").replace(**LINKS_016).validate()
    res = stability.linear_critical_speed(scn, v_grid_kmh=[20.0, 25.0, 30.0, 40.0, 50.0, 60.0], tol_kmh=0.5)
    v_eig = res["linear_critical_speed_kmh"]
    v_td = res["time_domain_smooth"]["critical_speed_kmh"]
    assert v_eig is not None and v_td is not None
    assert v_td == pytest.approx(v_eig, rel=0.05)
    # Physics of the first mode: without friction the link suspension has no lateral damping,
    # and the first mode to go unstable is the carbody's lateral mode carried along by the
    # wheelsets' kinematic oscillation ("body" or primary hunting): it runs at the wheelsets'
    # kinematic frequency V / lambda, with lambda the exact cone's pure-rolling wavelength
    # (tests/sim/test_klingel.py: eq. 12 times the cone's roll/contact-angle factor, 6.5 m here,
    # validated there to 1 % against free-wheelset runs). 3 %: the coupled mode's frequency is
    # pulled by the carbody's own 1.16 Hz.
    first = res["first_unstable_mode"]
    assert first["kind"] == "carbody lateral"
    tab = scn.table()
    lam = klingel_wavelength(tab.r0, tab.l0, 0.40) * _kinematic_wavelength(tab)
    assert first["freq_hz"] == pytest.approx(first["speed_kmh"] / 3.6 / lam, rel=0.03)


def test_time_domain_growth_rate_matches_the_least_damped_eigenvalue():
    # At 27 km/h (above the linear critical speed of 25.8 km/h; cone 0.4, friction-free,
    # Kalker linear) the carbody's lateral and yaw motion grow at the rate of the least damped
    # eigenvalue: windowed-RMS fit over the second half of a 20-s run (sim.analysis.rms_growth)
    # released from 0.3 mm (small: from 3 mm the carbody reaches its +-20 mm stops), against
    # Re s from mjd_transitionFD (+0.088 1/s). Tolerance 0.015 1/s: two decaying modes of nearly
    # the same frequency (1.15 and 1.18 Hz, Re s = -0.14 and -0.24 1/s) still beat with the
    # growing one in the second half (measured: lateral 0.010 low, yaw 0.002 high); a sign or
    # factor error cannot pass.
    from sim import stability
    scn = scenario.load(SC / "study_cone_0.40.toml").replace(**LINKS_016).validate()
    lin = stability.linear_scene(scn)
    e = stability.eigen(lin, 27.0)
    re = float(e["s"][stability.least_damped(e["s"])].real)
    smooth = scn.replace(method="linear", link_friction=False, spring_friction=False, y0_m=3e-4).validate()
    stable, s = stability._is_stable(smooth, 27.0, 20.0, "lateral")
    assert not stable
    assert re > 0.04
    assert s["carbody_lateral_growth_rate_per_s"] == pytest.approx(re, abs=0.015)
    assert s["carbody_yaw_growth_rate_per_s"] == pytest.approx(re, abs=0.015)



def test_step_bounds_keep_a_margin_below_the_first_blow_up():
    # The max-dt study (10 s, FASTSIM, against RK4 0.25 ms; sim.scenario.MAX_DT_S) on
    # study_0.18, the scene RK4 fails on first: RK4 at the scene's shipped step gives the
    # reference's outcome; the first status change, at a larger step, is a blow-up reported as
    # "diverged" with the numerical hint, and it lies beyond the shipped step. Euler keeps the
    # reference's status up to 2x its bound (1 ms) and blows up at 1.5 ms.
    from sim import numerics
    scn = scenario.load(SC / "study_0.18.toml")
    shipped, eu = scn.options.timestep, scenario.MAX_DT_S["Euler"]
    assert shipped <= scenario.MAX_DT_S["RK4"]
    res = numerics.max_stable_dt(scn, integrators=("RK4", "Euler"),
                                 dts=(eu, 1e-3, shipped, 2e-3, 2.5e-3, 3e-3), duration=10.0)
    assert res["reference"]["status"] == "ok"
    for integ, ok_to in (("RK4", shipped), ("Euler", 2 * eu)):
        r = res["integrators"][integ]
        assert r["largest_same_status_dt"] >= ok_to - 1e-12, integ
        ch = r["first_status_change"]
        assert ch is not None and ch["dt"] > ok_to, integ
        bad = next(x for x in r["runs"] if x["dt"] == ch["dt"])
        assert bad["status"] == "diverged" and bad["status_reason"].startswith(runner.NUMERICAL), bad
    assert res["integrators"]["RK4"]["largest_ok_dt"] >= shipped
