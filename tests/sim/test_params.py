"""Vehicle-parameter overrides: a scenario's ``[params.<section>]`` tables, ``Scenario.replace``'s
``"params.<section>.<key>"`` fields, sweeps over them and ``python -m sim run --param``.

The physics of a changed parameter (e.g. the pendulum formula at another link length) is tested
on the builder in tests/models/test_two_axle.py; here: that an override reaches the model the
run simulates, is recorded, and that bad ones are refused before anything runs."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from models.two_axle import builder
from sim import runner, scenario, sweep
from sim.__main__ import _param_overrides

REPO = pathlib.Path(__file__).resolve().parents[2]
CONE = REPO / "sim" / "scenarios" / "study_cone_0.40.toml"


def _scn_file(tmp_path, extra: str) -> pathlib.Path:
    p = tmp_path / "s.toml"
    p.write_text(CONE.read_text() + "\n" + extra)
    return p


def test_scenario_params_reach_the_built_model_and_the_summary(tmp_path):
    scn = scenario.load(_scn_file(tmp_path, "[params.hanger]\nlength = 0.3\n"))
    assert scn.params == (("hanger.length", 0.3),)
    sim = runner.prepare(scn)
    assert sim.info.params["hanger"]["length"] == 0.3
    # the run's suspension elements carry the hanger of that length: pendulum stiffness N / L
    assert all(pt["lat"][1] == pytest.approx(1.0 / 0.3, rel=1e-15) for pt in sim.info.points)
    dflt = runner.prepare(scenario.load(CONE))
    assert all(pt["lat"][1] == pytest.approx(1.0 / builder.load_params()["hanger"]["length"], rel=1e-15)
               for pt in dflt.info.points)
    summary, _ = runner.run(scn.replace(duration_s=0.01).validate(), None, record=False)
    assert summary["params"] == {"hanger.length": 0.3}
    assert dflt.info.params["hanger"]["length"] == builder.load_params()["hanger"]["length"]
    # the physical-link build follows it too: the guard stop as a link angle
    lk = runner.prepare(scn.replace(suspension="links", timestep=2.5e-4).validate()).model
    j = lk.joint("link0_left_front_lat")
    assert lk.jnt_range[j.id][1] == pytest.approx(
        np.arcsin(builder.load_params()["axle_guard"]["lateral_clearance"] / 0.3))


def test_stick_constraint_of_every_friction_joint_follows_the_parameters():
    # MuJoCo's dry friction is a soft constraint (solref / solimp of the friction-loss dofs):
    # params.toml [friction] sets it on every link hinge and leaf-spring slide, overridable
    # like any parameter (docs/validation/vehicle.md, "Dry friction in stick")
    # (the links build at the step its constraint timescales were set for: >= 2 dt, MuJoCo)
    scn = scenario.load(CONE).replace(suspension="links", timestep=2.5e-4).validate()
    for over, tc, dmax in (({}, 0.02, 0.95), ({"params.friction.timescale": 1e-3,
                                               "params.friction.dmax": 0.99}, 1e-3, 0.99)):
        m = runner.prepare(scn.replace(**over).validate()).model
        fr = m.dof_frictionloss > 0
        assert fr.sum() == 8 * 2 + 4                  # 8 links x 2 hinges, 4 leaf springs
        assert np.all(m.dof_solref[fr, 0] == tc) and np.all(m.dof_solimp[fr, 1] == dmax)


def test_replace_adds_and_replaces_overrides():
    scn = scenario.load(CONE).replace(**{"params.hanger.length": 0.25})
    s2 = scn.replace(**{"params.carbody.mass": 9000.0, "params.hanger.length": 0.3}).validate()
    assert s2.params == (("carbody.mass", 9000.0), ("hanger.length", 0.3))
    assert scn.params == (("hanger.length", 0.25),)                    # the original is unchanged
    assert s2.vehicle_params()["carbody"]["mass"] == 9000.0
    assert scenario.load(CONE).vehicle_params() == builder.load_params()


@pytest.mark.parametrize("key, value, match", [
    ("params.foo.x", 1.0, r"unknown section 'foo'.*valid: \['axle_guard', 'axlebox'"),
    ("params.hanger.lenght", 0.2, r"'hanger.lenght' is not a numeric parameter of \[hanger\] \(valid: .*'length'"),
    ("params.vehicle.name", 1.0, r"unknown section 'vehicle'"),
    ("params.track.r0", 0.45, r"\[track\] cannot be overridden"),
    ("params.hanger.length", -0.288, r"hanger.length must be > 0 like its default 0.288, got -0.288"),
    ("params.hanger.length", 0.0, r"must be > 0"),
    ("params.hanger.length", float("nan"), r"finite number, got nan"),
    ("params.hanger.length", True, r"finite number, got True"),
    ("params.hanger.length", "0.2", r"finite number, got '0.2'"),
    ("params.hanger.length", 10 ** 400, r"finite number"),
    # relations the geometry needs (models.two_axle.builder.check_params, .hanger.Hanger)
    ("params.hanger.length", 0.1, r"hanger length = 0.1 m does not fit 2 link\(s\)"),
    ("params.hanger.pin_radius", 0.04, r"pin_radius = 0.04 m must be smaller than its eye_radius"),
    ("params.axle_guard.lateral_clearance", 0.3, r"axle_guard.lateral_clearance = 0.3 m must lie in"),
    ("params.contact.nu", 0.6, r"contact.nu must be in \[0, 0.5\), got 0.6"),
    ("params.friction.dmax", 1.0, r"0 < dmin <= dmax < 1"),
    ("params.friction.dmin", 0.96, r"0 < dmin <= dmax < 1"),
    # the shipped scene's dt is 2 ms: MuJoCo would silently use 4 ms for a shorter one
    ("params.friction.timescale", 3e-3, r"friction.timescale = 0.003 s must be >= 2 dt = 0.004 s"),
])
def test_bad_overrides_are_refused_naming_value_and_range(key, value, match):
    with pytest.raises(ValueError, match=match):
        scenario.load(CONE).replace(**{key: value}).validate()


def test_bad_params_table_in_a_file_names_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"s.toml: params: hanger.length must be > 0"):
        scenario.load(_scn_file(tmp_path, "[params.hanger]\nlength = -1.0\n"))
    with pytest.raises(ValueError, match=r"params.link must be a table"):
        scenario.load(_scn_file(tmp_path, "[params]\nlink = 0.2\n"))
    p = tmp_path / "top.toml"
    p.write_text("params = 3\n" + CONE.read_text())
    with pytest.raises(ValueError, match=r"top.toml: params must be tables"):
        scenario.load(p)


def test_sweep_over_a_vehicle_parameter_quoted_or_as_tables(tmp_path):
    pts = []
    for form in ('"params.hanger.length" = [0.25, 0.3]', "params.hanger.length = [0.25, 0.3]"):
        f = tmp_path / "sw.toml"
        f.write_text(f'[sweep]\nbase = "{CONE}"\ntask = "run"\n[grid]\n{form}\n')
        sw = sweep.load(f)
        pts.append([(p.overrides, p.run_id) for p in sw.points])
    assert pts[0] == pts[1]                              # the same points, the same run ids
    assert [o for o, _ in pts[0]] == [(("params.hanger.length", 0.25),), (("params.hanger.length", 0.3),)]
    assert pts[0][0][1] != pts[0][1][1]
    f.write_text(f'[sweep]\nbase = "{CONE}"\n[grid]\n"params.hanger.length" = [0.25, -1.0]\n')
    with pytest.raises(ValueError, match="must be > 0"):     # refused before any run starts
        sweep.load(f)
    f.write_text(f'[sweep]\nbase = "{CONE}"\n[grid]\n"params.hanger.length" = [0.25]\n'
                 'params.hanger.length = [0.3]\n')
    with pytest.raises(ValueError, match="sw.toml: params.hanger.length is given twice"):
        sweep.load(f)
    ids = []
    for v in ("10000", "1.0e4"):      # an int and a float are the same point, the same run id
        f.write_text(f'[sweep]\nbase = "{CONE}"\n[grid]\n"params.carbody.mass" = [{v}]\n')
        ids.append(sweep.load(f).points[0].run_id)
    assert ids[0] == ids[1]


def test_recompute_uses_the_runs_elastic_constants():
    # a run with [params.contact] E = 1.05e11 must be recomputed with that E, not steel's: the
    # summary records the constants, the recompute passes them to every creep_forces call
    from sim import recompute
    import wheelrail
    assert recompute.elastic_constants({}) == {"E": 2.1e11, "nu": 0.28}      # older runs: steel
    el = recompute.elastic_constants({"contact_E_Pa": 1.05e11, "contact_nu": 0.3})
    assert el == {"E": 1.05e11, "nu": 0.3}
    case = {"a": 6e-3, "b": 4e-3, "fn": 6e4, "xi": 1e-4, "eta": 0.0, "phi": 0.0}
    inp = {k: np.array([v]) for k, v in case.items()}
    inp.update(t=np.array([0.0]), mu=np.array([0.3]), **el)
    forces, _ = recompute.recompute(inp, ["linear"], {})
    want = wheelrail.creep_forces(*case.values(), mu=0.3, method="linear", E=1.05e11, nu=0.3)
    steel = wheelrail.creep_forces(*case.values(), mu=0.3, method="linear")
    assert forces["linear"][0, 0] == pytest.approx(want.fx, rel=1e-12)
    assert abs(want.fx - steel.fx) > 0.3 * abs(steel.fx)        # G halved: a real difference
    scn = scenario.load(CONE).replace(duration_s=0.01, **{"params.contact.E": 1.05e11}).validate()
    summary, _ = runner.run(scn, None, record=False)
    assert (summary["contact_E_Pa"], summary["contact_nu"]) == (1.05e11, 0.28)


def test_cli_param_runs_get_their_own_default_folder(tmp_path, monkeypatch, capsys):
    from sim import __main__ as cli
    monkeypatch.chdir(tmp_path)
    for L in ("0.25", "0.3"):
        assert cli.main(["run", str(CONE), "--param", f"hanger.length={L}", "--duration", "0.01",
                         "--quiet"]) == 0
    for L in (0.25, 0.3):          # two folders, each with its own override recorded
        s = json.loads((tmp_path / "out" / f"study_cone_0.40_hanger.length={L:g}"
                        / "summary.json").read_text())
        assert s["params"] == {"hanger.length": L}
    assert cli.main(["run", str(CONE), "--param", "hanger.length=x", "--quiet"]) == cli.EXIT_INPUT
    assert "error: --param must be SECTION.KEY=NUMBER" in capsys.readouterr().err


def test_cli_param_option():
    assert _param_overrides(["hanger.length=0.3", "carbody.mass=9e3"]) == {
        "params.hanger.length": 0.3, "params.carbody.mass": 9000.0}
    for bad in ("hanger.length", "length=0.2", "hanger.length=abc"):
        with pytest.raises(ValueError, match="SECTION.KEY=NUMBER"):
            _param_overrides([bad])


@pytest.mark.parametrize("key, value", [("params.hanger.length", 1e6), ("params.carbody.mass", 1e-6),
                                        ("params.wheelset.mass", 1e12), ("params.contact.E", 2.1e5)])
def test_absurd_overrides_are_refused_with_the_physical_range(key, value):
    with pytest.raises(ValueError, match=rf"{key[7:]} = {value!r} is outside its physical range "
                                         r"\[.*\] \(models/two_axle/param_ranges.toml\)"):
        scenario.load(CONE).replace(**{key: value}).validate()


def test_every_numeric_parameter_has_a_range_holding_its_default():
    ranges = scenario.param_ranges()
    base = builder.load_params()
    for sec, tab in base.items():
        if sec in ("track", "vehicle") or not isinstance(tab, dict):
            continue
        for key, v in tab.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                lo, hi = ranges[sec][key]
                assert lo <= v <= hi, (sec, key, v, lo, hi)


def test_param_command_line_refuses_absurd_values(tmp_path, capsys):
    from sim import __main__ as cli
    assert cli.main(["run", str(CONE), "--quiet", "--out", str(tmp_path), "--param", "hanger.length=1e6"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "outside its physical range [0.05, 1]" in err[0]


def test_a_named_choice_can_be_overridden_and_is_checked():
    # text parameters of [hanger] / [leaf_spring] (friction_model) are choices, not numbers
    scn = scenario.load(CONE).replace(**{"params.hanger.friction_model": "dahl"}).validate()
    assert scn.vehicle_params()["hanger"]["friction_model"] == "dahl"
    assert all(pt["lat"][3] == 1 for pt in runner.prepare(scn).info.points)   # sim.suspension.DAHL
    with pytest.raises(ValueError, match="hanger.friction_model must be 'jenkins' or 'dahl'"):
        scenario.load(CONE).replace(**{"params.hanger.friction_model": "coulomb"}).validate()


def test_links_build_refuses_a_step_its_loops_cannot_keep():
    # MuJoCo raises a constraint timescale below 2 dt to 2 dt without a word (its refsafe): the
    # links build's loops (equality.timescale 1 ms) would go soft at a 1 ms step
    scn = scenario.load(CONE).replace(timestep=1e-3)
    with pytest.raises(ValueError, match=r"equality.timescale = 0.001 s .* >= 2 dt = 0.002 s.*dt <= 0.0005 s"):
        scn.replace(suspension="links").validate()
    scn.replace(suspension="links", timestep=5e-4).validate()
