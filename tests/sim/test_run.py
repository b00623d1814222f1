"""`python -m sim run`: outputs per docs/run_folder.md; derailing/diverging runs end with a status."""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest

from sim import __main__ as cli
from sim import scenario

SCN = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "study_cone_0.40.toml"
KEYS = ("stable", "growth_rate_per_s", "wavelength_m", "frequency_hz", "max_abs_wheelset_y_m", "status",
        "method", "speed_kmh", "conicity", "wall_s", "simulated_s", "scene", "mu", "dt", "integrator")


def _run(tmp_path, *extra, code=0):
    out = tmp_path / "run"
    assert cli.main(["run", str(SCN), "--out", str(out), "--quiet", *extra]) == code
    return json.loads((out / "summary.json").read_text()), np.load(out / "timeseries.npz"), out


def test_run_writes_summary_timeseries_and_figure(tmp_path):
    s, ts, out = _run(tmp_path, "--duration", "0.6")
    for k in KEYS:
        assert k in s, k
    assert s["status"] == "ok" and s["method"] == "fastsim" and s["conicity"] == 0.4
    assert s["simulated_s"] == pytest.approx(0.6, rel=1e-9)
    n = ts["t"].shape[0]
    assert ts["wheelset_y"].shape == (n, 2) and ts["carbody_yaw"].shape == (n,)
    for f in ("a", "b", "fn", "xi", "eta", "phi", "fx", "fy", "mz", "gamma", "r", "yr", "mu"):
        assert ts[f].shape == (n, 2, 2, 2), f
    assert ts["body_pos"].shape[:2] == (n, len(ts["body_names"]))
    assert ts["wheelset_y"][0, 0] == pytest.approx(0.003, abs=2e-5)       # initial offset
    assert np.all(ts["fn"][:, :, :, 0] > 0)                                # tread contacts loaded
    # body x in the track frame advances with the speed (90 km/h = 25 m/s); the carbody's own
    # longitudinal sway on its links is small (measured -4.8e-5 of the 15 m): 1e-3
    i = list(ts["body_names"]).index("carbody")
    assert ts["body_pos"][-1, i, 0] - ts["body_pos"][0, i, 0] == pytest.approx(25.0 * 0.6, rel=1e-3)
    assert (out / "wheelset_y.png").stat().st_size > 1000


def test_derailing_run_stops_with_status_and_keeps_outputs(tmp_path):
    # 200 km/h on the 0.4 cone: the hunting grows to the table's edge (15 mm): a real
    # derailment, reported as such (exit code 3), not as a numerical blow-up
    s, ts, _ = _run(tmp_path, "--speed-kmh", "200", "--duration", "3", code=cli.EXIT_DERAILED)
    assert s["status"] == "derailed" and "contact table" in s["status_reason"]
    assert not s["stable"]
    assert s["simulated_s"] < 3.0 and ts["t"].shape[0] > 5
    assert all(v is None or math.isfinite(v) for v in (s["growth_rate_per_s"], s["max_abs_wheelset_y_m"]))


def test_too_large_a_time_step_is_refused(tmp_path, capsys):
    # above the measured bound (sim.scenario.MAX_DT_S: Euler blows up from 1.5 ms on the study
    # scenes) the CLI refuses with one line naming dt and the allowed range, exit code 2
    out = tmp_path / "run"
    assert cli.main(["run", str(SCN), "--out", str(out), "--quiet", "--integrator", "Euler",
                     "--dt", "0.004"]) == cli.EXIT_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: dt = 0.004 s") and "(0, 0.0005] s" in err[0]
    assert not out.exists()


def test_blow_up_inside_the_flange_clearance_is_diverged_not_derailed():
    # The review's case: the 0.4 cone with RK4 5 ms (allowed only for dt studies) leaves both
    # rails at t = 0.06 s while |y| <= 4.2 mm, far inside the cone table's 15 mm: it cannot have
    # climbed a flange; it is a numerical blow-up, reported as "diverged" with the hint.
    from sim import runner
    scn = scenario.load(SCN).replace(timestep=5e-3, duration_s=0.3).validate(dt_study=True)
    s, _ = runner.run(scn, None, record=False)
    assert s["status"] == "diverged", s["status_reason"]
    assert s["status_reason"].startswith(runner.NUMERICAL)
    assert s["max_abs_wheelset_y_m"] < scn.table().flange_clearance
    assert json.dumps(runner._jsonable(s)).find("NaN") < 0


def test_flange_clearance_and_lift_status():
    # On the cone (no flange) the clearance is the table's lateral range; on S1002/60E1 (the
    # study's 0.18 scene) it is where the first touching contact steeper than FLANGE_ANGLE
    # appears, and no touching contact inside it is that steep. A lifted wheelset beyond the
    # clearance derailed; inside it, the run diverged.
    from sim import runner
    from wheelrail.geometry import FLANGE_ANGLE
    cone = scenario.load(SCN).table()
    assert cone.flange_clearance == pytest.approx(min(-cone.y0, cone.y0 + (cone.n - 1) * cone.dy))
    tab = scenario.load(SCN.with_name("study_0.18.toml")).table()
    c = tab.flange_clearance
    y = tab.y0 + tab.dy * np.arange(tab.n)
    steep = np.any((tab.data[:, :, 8, :] <= 1e-6) & (tab.data[:, :, 1, :] > FLANGE_ANGLE), axis=(0, 1))
    assert np.any(steep[np.isclose(np.abs(y), c)]) and not np.any(steep[np.abs(y) < c - 1e-12])
    assert runner._lift_status(c + 1e-4, c, 1.0)[0] == "derailed"
    st, why = runner._lift_status(c - 1e-3, c, 1.0)
    assert st == "diverged" and why.startswith(runner.NUMERICAL)


@pytest.mark.parametrize("key, value, match", [
    ("flexibility", '"tree"', r"flexibility must be one of \('three', 'single'\)"),
    ("speed_kmh", '"fast"', r"speed_kmh must be a number, got 'fast'"),
    ("yaw0_rad", "0.5", r"yaw0_rad must be in \[-0.02, 0.02\] rad"),
    ("integrator", '"implicitfast"', r"integrator must be one of \('RK4', 'Euler'\).*callback"),
    ("mu", "2.5", r"mu must be in \[0, 2\]"),
    ("dt_s", "3e-3", r"dt = 0.003 s is outside the allowed range \(0, 0.002\] s"),
    ("grid", '"20"', r"grid must be a pair of integers"),
    ("duration_s", "0.0", r"duration_s must be in \(0, 3600\] s, got 0.0"),
])
def test_scenario_values_are_validated_with_their_name_and_range(tmp_path, key, value, match):
    p = tmp_path / "bad.toml"
    p.write_text(f"[track]\nconicity = 0.4\n[run]\n{key} = {value}\n")
    with pytest.raises(ValueError, match=match):
        scenario.load(p)


def test_critical_speed_bounds_must_be_ordered(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[track]\nconicity = 0.4\n[critical_speed]\nv_lo_kmh = 300.0\nv_hi_kmh = 250.0\n")
    with pytest.raises(ValueError, match=r"v_lo_kmh must be < v_hi_kmh, got 300.0 >= 250.0"):
        scenario.load(p)
    with pytest.raises(ValueError, match="flexibility"):         # replace() + validate() too
        scenario.load(SCN).replace(flexibility="tree").validate()


def test_low_friction_run_gives_a_result(tmp_path):
    s, ts, _ = _run(tmp_path, "--mu", "0.1", "--duration", "1.0")
    assert s["status"] == "ok" and s["mu"] == 0.1
    # with mu = 0.1 the tangential force is bounded by mu fn (Coulomb)
    ft = np.hypot(ts["fx"], ts["fy"])
    assert np.nanmax(ft / np.where(ts["fn"] > 0, ts["fn"], np.nan)) <= 0.1 * (1 + 1e-6)


def test_scenario_errors_name_the_bad_value(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('[run]\nspeed_kmh = 90\nmethd = "linear"\n')
    with pytest.raises(ValueError, match="methd"):
        scenario.load(p)
    p.write_text('[track]\nconicity = 1.5\n')
    with pytest.raises(ValueError, match="conicity"):
        scenario.load(p)


def test_flange_contact_run_on_real_profiles_ends_cleanly(tmp_path):
    # worn S1002 on 60E1 (the study's 0.4 scene) at 120 km/h: the hunting grows into flange
    # contact (second contact point loaded); the run must end with a result, never NaN
    p = pathlib.Path(SCN).with_name("study_0.40.toml")
    out = tmp_path / "flange"
    code = cli.main(["run", str(p), "--out", str(out), "--quiet", "--speed-kmh", "120", "--duration", "2.5"])
    s = json.loads((out / "summary.json").read_text())
    ts = np.load(out / "timeseries.npz")
    assert s["status"] in ("ok", "derailed") and s["status_reason"] is not None
    assert code == cli.exit_code(s["status"])
    assert np.nanmax(ts["fn"][:, :, :, 1]) > 1e3          # the flange-side point carried load
    assert np.all(np.isfinite(ts["wheelset_y"]))


def test_lifting_wheel_is_handled(tmp_path):
    # Kick the front wheelset into a roll (0.3 rad/s: its left wheel rises at 0.22 m/s): the wheel
    # lifts off (no tension, fn = 0) and lands again; the run goes on, finite, status "ok". (At
    # 1 rad/s the other wheel's landing is a 0.7 MN impact, the same at dt/4, which the runner stops
    # by design (10x the static wheel load): the leaf springs' mass rides on the axle box in the
    # element build; the link build with that mass on its boxes gives the same 0.72 MN.)
    from sim import coupling, runner
    scn = scenario.load(SCN).replace(duration_s=0.4, log_dt_s=0.001, timestep=1e-3).validate()
    sim = runner.prepare(scn)
    sim.data.qvel[sim.ws_dadr[0] + 3] = 0.3
    with coupling.installed():
        ser, status, why = runner.simulate(sim, 0.4, record=False)
    load = np.nansum(ser["fn"][:, 0], axis=2)          # (n, side): wheel loads of the front wheelset
    assert status == "ok", why
    assert np.min(load[:, 0]) == 0.0                    # the left wheel was in the air
    assert load[-1, 0] > 0.0                            # and landed
    assert np.all(np.isfinite(ser["wheelset_y"])) and np.all(load >= 0.0)


def test_critical_speed_command_brackets_the_study_result(tmp_path):
    # The study (Szeszycki et al. 2024, Fig. 7) saw hunting growth at 90 km/h for conicity 0.4:
    # the time-domain critical speed of the 0.4 cone scene lies below 90 km/h and the bisection
    # keeps a stable lower and an unstable upper end. Coarse and short (RK4 1 ms) to stay cheap.
    # From 60 km/h: below ~50 km/h the carbody's yaw mode is unstable too (a second, low-speed
    # range, docs/validation/vehicle.md), which a bisection over one crossing must not straddle.
    p = tmp_path / "cone04.toml"
    text = SCN.read_text().replace("dt_s = 2.5e-4", "dt_s = 1e-3").replace("v_lo_kmh = 30.0", "v_lo_kmh = 60.0")
    text = text.replace("v_hi_kmh = 250.0", "v_hi_kmh = 90.0").replace("tol_kmh = 2.0", "tol_kmh = 12.0")
    p.write_text(text.replace("duration_s = 6.0", "duration_s = 4.0"))
    assert cli.main(["critical-speed", str(p), "--out", str(tmp_path / "crit"), "--quiet"]) == 0
    res = json.loads((tmp_path / "crit" / "critical_speed.json").read_text())
    lo, hi = res["bracket_kmh"]
    assert 60.0 <= lo < res["critical_speed_kmh"] < hi <= 90.0 and hi - lo <= 12.0
    by_v = {r["speed_kmh"]: r["stable"] for r in res["runs"]}
    assert by_v[lo] is True and by_v[hi] is False


def test_contact_positions_are_logged(tmp_path):
    s, ts, _ = _run(tmp_path, "--duration", "0.2")
    cp = ts["contact_pos"]                                  # (n, wheelset, side, point, xyz)
    assert cp.shape == ts["fn"].shape + (3,)
    assert np.all(np.isnan(cp[:, :, :, 1]))                 # the cone has no second point
    # tread contacts: on the rails (|Y| ~ l0 = 0.75 m), at the rail top (Z ~ 0), under the axles
    assert np.allclose(np.abs(cp[:, :, :, 0, 1]), 0.75, atol=0.02)
    assert np.allclose(cp[:, :, :, 0, 2], 0.0, atol=1e-3)
    assert np.allclose(cp[:, 0, :, 0, 0] - cp[:, 1, :, 0, 0], 9.0, atol=0.01)


def test_study_command_runs_the_three_scenes(tmp_path):
    assert cli.main(["study", "--out", str(tmp_path), "--duration", "0.3", "--no-extras", "--quiet"]) == 0
    rows = json.loads((tmp_path / "study_summary.json").read_text())
    assert [r["conicity"] for r in rows] == [0.18, 0.4, 0.05]
    for r in rows:
        assert r["speed_kmh"] == 90.0 and r["y0_m"] == 0.003 and r["status"] == "ok"
        d = tmp_path / r["scenario"]
        assert (d / "summary.json").exists() and (d / "timeseries.npz").exists() and (d / "wheelset_y.png").exists()


def test_ramp_down_lowers_the_speed_and_records_the_envelope(tmp_path):
    from sim import stability
    scn = scenario.load(SCN).replace(timestep=1e-3).validate()
    res = stability.ramp_down(scn, tmp_path, v_start_kmh=90.0, v_end_kmh=80.0, rate_kmh_per_s=10.0)
    env = res["envelope"]
    v = [r["speed_kmh"] for r in env]
    assert res["status"] == "ok" and v[0] == pytest.approx(90.0) and v[-1] == pytest.approx(80.0, abs=0.2)
    assert all(b <= a for a, b in zip(v, v[1:]))                   # monotone ramp
    assert all(r["amplitude_m"] > 1e-3 for r in env)               # 90 -> 80 km/h: still hunting (cone 0.4)
    assert res["critical_speed_kmh"] is None                        # not reached above 80 km/h
    assert (tmp_path / "ramp_down.json").exists()


def test_the_logs_evaluation_serves_the_next_steps_first_stage_bit_for_bit():
    # The runner evaluates the kernels at every logged state; the next RK4 step's first stage
    # is that same state and takes the kept forces (sim.coupling.kernel.memo_take) instead of
    # evaluating again: the trajectory must be the one of plain stepping, bit for bit, with one
    # evaluation fewer per logged sample after the first
    from sim import coupling, runner
    import mujoco
    scn = scenario.load(SCN).replace(duration_s=0.4).validate()
    sim = runner.prepare(scn)
    with coupling.installed():
        ser, status, _ = runner.simulate(sim, 0.4, record=False)
    nstep = int(round(sim.data.time / sim.model.opt.timestep))
    bare = runner.prepare(scn)
    with coupling.installed():
        mujoco.mj_step(bare.model, bare.data, nstep=nstep)
    assert status == "ok"
    assert np.array_equal(sim.data.qpos, bare.data.qpos) and np.array_equal(sim.data.act, bare.data.act)
    nlog = len(ser["t"])
    calls = sim.data.userdata[coupling.H_NCALL]
    # four stages a step, one evaluation a logged sample, one first stage fewer per sample but
    # the last: 4 nstep + nlog - (nlog - 1)
    assert nlog > 10 and calls == 4 * nstep + 1 == bare.data.userdata[coupling.H_NCALL] + 1


def test_no_memo_where_mujoco_adds_passive_forces_of_its_own():
    # the flexible carbody's bending hinge has stiffness and damping: MuJoCo's own passive force
    # on it comes before the callback's, so the kept sum would add in another order (pack)
    from sim import coupling, runner
    scn = scenario.load(SCN)
    assert runner.prepare(scn).data.userdata[coupling.H_OFF_MEMO] > 0
    flex = runner.prepare(scn.replace(carbody="flexible").validate())
    assert flex.data.userdata[coupling.H_OFF_MEMO] == 0


@pytest.mark.parametrize("case", ["quiet", "lifting", "derailing", "blow-up", "bad-acceleration"])
def test_the_compiled_loop_logs_what_the_python_loop_logs(monkeypatch, case):
    # sim.stepping.advance steps and logs while the samples are quiet and hands back the first
    # one that is not: the series, the status and its reason must be those of the Python loop,
    # bit for bit, for a quiet run, a lifting wheel (its samples go to the Python loop), a
    # derailment, a numerical blow-up (RK4 5 ms, as above) and MuJoCo's bad-acceleration warning
    # (a force of 1e16 N on the carbody: MuJoCo warns and resets), the status found at the same
    # sample
    from sim import coupling, runner, stepping
    assert stepping.available()
    scn = scenario.load(SCN).replace(duration_s=0.4).validate()
    if case == "lifting":
        scn = scn.replace(log_dt_s=0.001, timestep=1e-3).validate()
    if case == "derailing":
        scn = scn.replace(speed_kmh=200.0, duration_s=3.0).validate()
    if case == "blow-up":
        scn = scn.replace(timestep=5e-3, duration_s=0.3).validate(dt_study=True)
    res = []
    for compiled in (True, False):
        if not compiled:
            monkeypatch.setattr(stepping, "available", lambda: False)
        sim = runner.prepare(scn)
        if case == "lifting":
            sim.data.qvel[sim.ws_dadr[0] + 3] = 0.3
        if case == "bad-acceleration":
            sim.data.qfrc_applied[sim.car_dadr + 1] = 1e16
        with coupling.installed():
            res.append(runner.simulate(sim, scn.duration_s, record=True))
    (a, st_a, why_a), (b, st_b, why_b) = res
    assert (st_a, why_a) == (st_b, why_b)
    assert st_a == {"quiet": "ok", "lifting": "ok", "derailing": "derailed", "blow-up": "diverged",
                    "bad-acceleration": "diverged"}[case]
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True), k
    if case == "lifting":
        assert np.min(np.nansum(a["fn"][:, 0], axis=2)[:, 0]) == 0.0     # the wheel did lift
    if case == "bad-acceleration":
        assert "mjWARN_BADQACC" in why_a
