"""Commands check their inputs before running, and an interrupted run keeps what it computed."""
from __future__ import annotations

import json
import pathlib

import pytest

from sim import __main__ as cli
from sim import scenario

REPO = pathlib.Path(__file__).resolve().parents[2]
KLINGEL = REPO / "sim" / "scenarios" / "klingel_wheelset.toml"


def _one_error_line(capsys, *words):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    for w in words:
        assert w in err[0], (w, err[0])


@pytest.fixture
def no_runs(monkeypatch):
    """Any simulation started fails the test: the inputs must be refused before."""
    from sim import runner, numerics

    def boom(*a, **k):
        raise AssertionError("a simulation was started")
    monkeypatch.setattr(runner, "run", boom)
    monkeypatch.setattr(runner, "prepare", boom)
    monkeypatch.setattr(numerics, "dt_study", boom)


@pytest.mark.parametrize("args,words", [
    (["--log-every", "0"], ["--log-every must be >= 1, got 0"]),
    (["--patch-every", "-1"], ["--patch-every must be >= 0, got -1"]),
])
def test_run_options_are_checked_before_the_run(tmp_path, capsys, no_runs, args, words):
    assert cli.main(["run", str(KLINGEL), "--quiet", "--out", str(tmp_path / "o"), *args]) == cli.EXIT_INPUT
    _one_error_line(capsys, *words)


@pytest.mark.parametrize("args,words", [
    (["--method", "exact", "--exact-ftol", "2e-3"], ["exact_ftol must be in [0, 0.001]", "0.002"]),
    (["--method", "exact", "--exact-ftol=-1e-5"], ["exact_ftol must be in [0, 0.001]", "-1e-05"]),
    (["--exact-ftol", "1e-4"], ["exact_ftol = 0.0001 applies to method 'exact' only"]),
])
def test_exact_ftol_option_is_checked_before_the_run(tmp_path, capsys, no_runs, args, words):
    assert cli.main(["run", str(KLINGEL), "--quiet", "--out", str(tmp_path / "o"), *args]) == cli.EXIT_INPUT
    _one_error_line(capsys, *words)


def test_exact_ftol_option_reaches_the_run(tmp_path, monkeypatch, capsys):
    from sim import runner
    seen = []

    def fake_run(scn, out, **kw):      # records the scenario the command would run, runs nothing
        seen.append(scn)
        raise RuntimeError("not run")
    monkeypatch.setattr(runner, "run", fake_run)
    for extra, want in (([], 1e-4), (["--exact-ftol", "0"], 0.0), (["--exact-ftol", "1e-3"], 1e-3)):
        try:
            cli.main(["run", str(KLINGEL), "--quiet", "--out", str(tmp_path / "o"), "--method",
                      "exact", *extra])
        except RuntimeError:
            pass
        assert seen[-1].exact_ftol_used == want
    assert len(seen) == 3


def test_out_that_is_a_file_is_refused_before_the_run(tmp_path, capsys, no_runs):
    f = tmp_path / "afile"
    f.write_text("x")
    assert cli.main(["run", str(KLINGEL), "--quiet", "--out", str(f)]) == cli.EXIT_INPUT
    _one_error_line(capsys, "is a file, not a folder")


@pytest.mark.parametrize("args,words", [(["--n", "0"], ["--n must be >= 1, got 0"]),
                                        (["--dt0=-1e-3"], ["--dt0 must be a finite number > 0"]),
                                        (["--duration", "0"], ["--duration must be a finite number > 0"])])
def test_dt_study_options_are_checked(tmp_path, capsys, no_runs, args, words):
    assert cli.main(["dt-study", str(KLINGEL), "--quiet", "--out", str(tmp_path / "o"), *args]) == cli.EXIT_INPUT
    _one_error_line(capsys, *words)


def _scenario(tmp_path, extra_run="", name=None):
    text = KLINGEL.read_text()
    if name is not None:
        text = text.replace('name = "klingel_wheelset"', f"name = {json.dumps(name)}")
    text = text.replace("[run]\n", f"[run]\n{extra_run}\n")
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("grid,match", [("[1, 1]", r"run\.grid mx must be an integer in \[2, 4096\], got 1"),
                                        ("[20, 5000]", r"run\.grid my must be an integer in \[2, 4096\], got 5000")])
def test_scenario_grid_has_the_api_range(tmp_path, grid, match):
    with pytest.raises(ValueError, match=match):
        scenario.load(_scenario(tmp_path, f"grid = {grid}"))


@pytest.mark.parametrize("name", ["../../x", "a/b", "..", "", "x\\y", "a\nb"])
def test_meta_name_must_be_a_plain_file_name(tmp_path, name):
    with pytest.raises(ValueError, match="meta.name must be a plain file name"):
        scenario.load(_scenario(tmp_path, name=name))


@pytest.mark.parametrize("loop", ["compiled", "python"])
def test_interrupted_run_writes_what_it_has(tmp_path, monkeypatch, capsys, loop):
    # Ctrl-C arrives as a KeyboardInterrupt: in the compiled loop (sim.stepping) it is raised when
    # the loop hands back to Python, here once it has logged 40 samples; in the Python loop (where
    # the compiled one is not available) at the 40th step. Either way the 40 rows logged so far
    # are kept.
    import mujoco
    from sim import stepping
    calls = {"n": 0}
    if loop == "compiled":
        assert stepping.available()
        real = stepping.advance

        def advance(*a):
            out = real(*a)
            if a[1][0] >= 40:              # done[0]: the samples logged
                raise KeyboardInterrupt
            return out
        monkeypatch.setattr(stepping, "advance", advance)
        monkeypatch.setattr(stepping, "warm_up", lambda: None)     # not a call of the run's
    else:
        real = mujoco.mj_step

        def step(*a, **k):
            calls["n"] += 1
            if calls["n"] == 40:
                raise KeyboardInterrupt
            return real(*a, **k)
        monkeypatch.setattr(mujoco, "mj_step", step)
        monkeypatch.setattr(stepping, "available", lambda: False)
    out = tmp_path / "run"
    code = cli.main(["run", str(KLINGEL), "--quiet", "--out", str(out), "--duration", "2"])
    assert code == cli.EXIT_INTERRUPTED == 130
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and "Ctrl-C" in s["status_reason"]
    import numpy as np
    with np.load(out / "timeseries.npz") as z:
        t = z["t"]
        assert len(t) == 40 and np.all(np.isfinite(t)) and np.all(np.isfinite(z["wheelset_y"][:, 0]))
    assert 0 < s["simulated_s"] < 2.0
    assert not list(out.glob(".*partial*"))


def test_interrupt_while_writing_the_recording_leaves_no_partial_file(tmp_path, monkeypatch, capsys):
    from viz import rerun_log

    def half_written(path, *a, **k):
        pathlib.Path(path).write_bytes(b"partial")
        raise KeyboardInterrupt
    monkeypatch.setattr(rerun_log, "write_recording", half_written)
    out = tmp_path / "run"
    code = cli.main(["run", str(KLINGEL), "--quiet", "--out", str(out), "--duration", "0.1", "--rrd"])
    assert code == cli.EXIT_INTERRUPTED
    assert (out / "summary.json").exists() and not (out / "recording.rrd").exists()
    assert not list(out.glob(".*partial*"))


def test_short_run_verdict_is_undetermined_with_consistent_amplitudes(tmp_path):
    # study_cone_0.18 oscillates at about 2.6 Hz: 0.5 s cover fewer than two cycles (undetermined);
    # 1 s cover 2.6 and give the 3 s run's verdict; the final amplitude never exceeds the largest
    from sim import runner
    base = scenario.load(REPO / "sim" / "scenarios" / "study_cone_0.18.toml")
    res = {d: runner.run(base.replace(duration_s=d).validate(), None, record=False)[0] for d in (0.5, 1.0, 3.0)}
    s = res[0.5]
    assert s["status"] == "ok"
    assert s["verdict"] == "undetermined" and s["stable"] is None
    assert "oscillation cycles" in s["verdict_reason"] and "run longer" in s["verdict_reason"]
    assert res[1.0]["verdict"] == res[3.0]["verdict"] == "stable" and res[1.0]["stable"] is True
    for r in res.values():
        assert r["final_amplitude_m"] <= r["max_abs_wheelset_y_m"]


def test_verdict_rule():
    from sim.runner import _verdict
    assert _verdict("ok", "", True, 1.4, 3.0)[0] == "stable"
    assert _verdict("ok", "", False, 1.4, 3.0)[0] == "unstable"
    assert _verdict("ok", "", False, 1.4, 1.0)[0] == "undetermined"
    assert _verdict("ok", "", True, float("nan"), 10.0)[0] == "undetermined"
    assert _verdict("derailed", "flange climb", False, 1.4, 3.0)[0] == "unstable"
    assert _verdict("interrupted", "Ctrl-C", False, 1.4, 3.0)[0] == "undetermined"
