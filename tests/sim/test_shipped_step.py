"""The step the study scenes ship with is converged: halving it moves nothing the study reports.

Criterion (convergence study, shipped step against half of it, each scene's own 10 s run):
the same status and verdict; the growth rate within 2 % or 0.005 1/s, whichever is larger;
the frequency within 0.5 %; and, where the run has settled on its limit cycle, the limit-cycle
amplitude within 1 %. A run has settled when its late growth rate (sim.analysis, the last 20 %
of the run) is below 0.01 1/s in magnitude: its amplitude then changes by less than 2 % over
that 2 s window. A run still growing or decaying at its end has no limit-cycle amplitude yet; its
end amplitude follows exp(rate * t), so the growth-rate criterion bounds it.
"""
from __future__ import annotations

import pathlib

import pytest

from sim import runner, scenario

SC = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios"
STUDY = sorted(p.stem for p in SC.glob("study_*.toml"))
SETTLED_RATE = 0.01      # 1/s, |late growth rate| below which the run is on its limit cycle


def test_the_study_scenes_are_found():
    assert len(STUDY) == 6, STUDY


@pytest.mark.parametrize("name", STUDY)
def test_halving_the_shipped_step_moves_no_reported_result(name):
    scn = scenario.load(SC / f"{name}.toml")
    dt = scn.options.timestep
    s1, _ = runner.run(scn, None, record=False)
    s2, _ = runner.run(scn.replace(timestep=dt / 2).validate(), None, record=False)
    assert s1["status"] == s2["status"] == "ok"
    assert s1["verdict"] == s2["verdict"]
    g1, g2 = s1["growth_rate_per_s"], s2["growth_rate_per_s"]
    assert abs(g1 - g2) <= max(0.02 * abs(g2), 0.005), (g1, g2)
    assert s1["frequency_hz"] == pytest.approx(s2["frequency_hz"], rel=5e-3)
    if abs(s2["growth_rate_late_per_s"]) < SETTLED_RATE:
        a1, a2 = s1["final_amplitude_m"], s2["final_amplitude_m"]
        assert abs(a1 - a2) <= 0.01 * a2, (a1, a2)


def test_rk4_step_limit_on_the_axes():
    # RK4's stability interval: -2.785293 on the real axis (Hairer & Wanner II, Fig. IV.2.1
    # region; the real root of |R(z)| = 1), 2 sqrt(2) on the imaginary axis
    from sim import numerics
    assert numerics.rk4_step_limit(-1.0 + 0j) == pytest.approx(2.785293, rel=1e-5)
    assert numerics.rk4_step_limit(-1e3 + 0j) == pytest.approx(2.785293e-3, rel=1e-5)
    assert numerics.rk4_step_limit(1j) == pytest.approx(2 * 2 ** 0.5, rel=1e-5)
    assert numerics.rk4_step_limit(0.01 + 1j) == float("inf")


@pytest.mark.parametrize("name", STUDY)
def test_the_shipped_step_lies_inside_the_fastest_modes_rk4_limit(name):
    # each scene's fastest mode (the linearised scene at 90 km/h, sim.numerics.fastest_modes:
    # a wheelset's spin against its longitudinal creep, or its bounce on the Hertzian contact)
    # sets an RK4 step limit; the shipped step keeps at least 8 % below it
    from sim import numerics
    scn = scenario.load(SC / f"{name}.toml")
    r = numerics.fastest_modes(scn, n=1)
    assert scn.options.timestep <= 0.92 * r["rk4_limit_s"], (scn.options.timestep, r["modes"][0])


def test_study_0_18_steps_past_its_axles_own_spin_limit_only_with_the_scaled_inertia():
    # study_0.18 (S1002/60E1, two points in contact per wheel) is the scene whose spin mode is
    # fastest: with the axle's own polar moment its RK4 limit lies below the shipped 1.5 ms (at
    # 1.5 ms that run's growth rate is 16 % off, docs/validation/vehicle.md), with the scene's
    # spin_inertia_scale above it
    from sim import numerics
    scn = scenario.load(SC / "study_0.18.toml")
    assert scn.options.spin_inertia_scale > 1.0
    own = numerics.fastest_modes(scn.replace(spin_inertia_scale=1.0), n=1)
    assert own["modes"][0]["dofs"][0].startswith("spin")
    assert own["rk4_limit_s"] < scn.options.timestep < numerics.fastest_modes(scn, n=1)["rk4_limit_s"]


def test_the_scaled_spin_inertia_moves_the_growth_rate_by_less_than_the_step_criterion():
    # the cost of study_0.18's spin_inertia_scale, against the axle's own inertia at a converged
    # step of each (0.75 ms: half the shipped step; with the own inertia 0.75 ms lies inside
    # its 1.39 ms limit): the same verdict and frequency, the growth rate within the shipped
    # step's criterion (2 %; measured 0.7 % at 1.25, linear in the scale: 1.4 % at 1.5)
    scn = scenario.load(SC / "study_0.18.toml")
    half = scn.options.timestep / 2
    s1, _ = runner.run(scn.replace(timestep=half).validate(), None, record=False)
    s0, _ = runner.run(scn.replace(timestep=half, spin_inertia_scale=1.0).validate(), None, record=False)
    assert s1["status"] == s0["status"] == "ok" and s1["verdict"] == s0["verdict"]
    g1, g0 = s1["growth_rate_per_s"], s0["growth_rate_per_s"]
    assert abs(g1 - g0) <= 0.02 * abs(g0), (g1, g0)
    assert s1["frequency_hz"] == pytest.approx(s0["frequency_hz"], rel=5e-3)


def test_a_lower_speed_scales_the_step_down():
    # the spin mode's rate ~ 1/V: a run below the scene's speed takes the step scaled with V
    # (Scenario.step_at), above it the scene's own; an explicit step is kept
    scn = scenario.load(SC / "study_0.40.toml")
    dt, v = scn.options.timestep, scn.speed_kmh
    assert scn.replace(speed_kmh=v / 3).options.timestep == pytest.approx(dt / 3)
    assert scn.replace(speed_kmh=2 * v).options.timestep == dt
    assert scn.replace(speed_kmh=v / 3, timestep=1e-4).options.timestep == 1e-4


def test_the_step_scales_from_the_speed_it_was_chosen_for():
    # lowered, raised and lowered again: the same step as lowered at once; a step given with
    # a speed is chosen for that speed, and a lower one scales it
    scn = scenario.load(SC / "study_0.40.toml")
    dt, v = scn.options.timestep, scn.speed_kmh
    once = scn.replace(speed_kmh=v / 2).options.timestep
    assert scn.replace(speed_kmh=2 * v).replace(speed_kmh=v / 2).options.timestep == pytest.approx(once)
    assert scn.replace(speed_kmh=v / 2).replace(speed_kmh=v).options.timestep == pytest.approx(dt)
    own = scn.replace(timestep=1e-3)
    assert own.replace(speed_kmh=v / 2).options.timestep == pytest.approx(5e-4)
    assert own.replace(speed_kmh=v).options.timestep == pytest.approx(1e-3)
