"""The command line: run with a Rerun recording, then recompute, as an engineer would."""
import csv
import json
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_run_rrd_then_recompute(tmp_path):
    out = tmp_path / "run"
    scn = REPO / "sim" / "scenarios" / "study_cone_0.40.toml"
    cmd = [sys.executable, "-m", "sim", "run", str(scn), "--out", str(out), "--duration", "0.6",
           "--quiet", "--rrd", "--patch-every", "20"]
    subprocess.run(cmd, cwd=REPO, check=True, capture_output=True, timeout=600)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["method"] == "fastsim"
    rec = out / "recording.rrd"
    assert rec.exists() and rec.stat().st_size > 10_000
    import rerun as rr

    paths = set()
    for chunk in rr.chunk.RrdReader(str(rec)).stream():
        p = getattr(chunk, "entity_path", None)
        if p is not None:
            paths.add(str(p))
    assert any("wheelset" in p for p in paths), sorted(paths)[:20]
    # recompute one cycle; 0.6 s at 90 km/h holds less than a full hunting cycle of the 0.4
    # cone (f ~ 3.4 Hz), so give the window explicitly
    subprocess.run([sys.executable, "-c",
                    "import sys; from sim import recompute; "
                    "recompute.main(sys.argv[1], methods=['linear', 'fastsim'], cycle=(0.2, 0.5), "
                    "figures=False, quiet=True)", str(out)],
                   cwd=REPO, check=True, capture_output=True, timeout=600)
    with open(out / "comparison.csv") as f:
        rows = list(csv.DictReader(f))
    # the reference (exact) is always recomputed; against itself its errors are zero
    by = {r["method"]: r for r in rows}
    assert set(by) == {"exact", "linear", "fastsim"}
    assert float(by["exact"]["fy_max_err_N"]) == 0.0
    assert float(by["fastsim"]["fy_max_err_N"]) > 0.0
    assert set(rows[0]) >= {"method", "fx_max_err_N", "fy_max_err_N", "fx_rms_err_N",
                            "fy_rms_err_N", "us_per_call"}


def test_recompute_command_exists():
    r = subprocess.run([sys.executable, "-m", "sim", "recompute", "--help"], cwd=REPO,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "RUN_DIR" in r.stdout.upper()


def test_input_errors_are_one_line_with_exit_code_2(tmp_path, capsys):
    from sim import __main__ as cli
    bad = tmp_path / "bad.toml"
    bad.write_text('[run]\nspeed_kmh = "fast"\n')
    assert cli.main(["run", str(bad), "--quiet"]) == cli.EXIT_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "speed_kmh" in err[0] and "Traceback" not in err[0]
    assert cli.main(["run", str(tmp_path / "missing.toml")]) == cli.EXIT_INPUT
    assert capsys.readouterr().err.startswith("error: ")


def test_run_exit_codes_follow_the_status(tmp_path, monkeypatch, capsys):
    # exit code 4 for a run that diverged (the 0.4 cone at RK4 5 ms: a blow-up, the bound lifted
    # for this test only), with every output still written; the codes are in --help
    from sim import __main__ as cli
    from sim import scenario
    assert [cli.exit_code(s) for s in ("ok", "derailed", "diverged")] == [0, 3, 4]
    monkeypatch.setitem(scenario.MAX_DT_S, "RK4", 5e-3)
    out = tmp_path / "run"
    scn = REPO / "sim" / "scenarios" / "study_cone_0.40.toml"
    assert cli.main(["run", str(scn), "--out", str(out), "--quiet", "--dt", "5e-3",
                     "--duration", "0.3"]) == cli.EXIT_DIVERGED
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and (out / "timeseries.npz").exists()
    assert "exit code 4" in capsys.readouterr().err


def test_help_gives_si_units_and_exit_codes(capsys):
    from sim import __main__ as cli
    with pytest.raises(SystemExit) as e:
        cli.main(["run", "--help"])
    assert e.value.code == 0
    h = " ".join(capsys.readouterr().out.split())
    for text in ("scenario file (TOML", "--duration DURATION simulated time (s)", "--dt DT time step (s)",
                 "(0, 0.002] for RK4", "--mu MU friction coefficient", "vehicle speed (km/h)",
                 "--log-every LOG_EVERY recording: log every N-th", "exit codes: 0 ok", "3 a run ended 'derailed'",
                 "4 a run ended 'diverged'"):
        assert text in h, text


def test_contact_demo_times_each_method_after_a_warm_up(monkeypatch, tmp_path):
    # The first call of a method compiles its kernels (numba JIT); timings must not include it.
    # A fake clock makes the first call of each method cost 1000 s and every later one 1 us:
    # the reported time per call is then 1 us if the warm-up is left out, > 1 s if not.
    from sim import contact_demo
    clock = {"t": 0.0}
    seen = set()
    real = contact_demo.wheelrail.creep_forces

    def fake(*args, method, **kw):
        clock["t"] += 1e-6 if method in seen else 1000.0
        seen.add(method)
        return real(*args, method=method, **kw)

    monkeypatch.setattr(contact_demo.wheelrail, "creep_forces", fake)
    monkeypatch.setattr(contact_demo.time, "perf_counter", lambda: clock["t"])
    _, _, _, timing = contact_demo.compute(methods=["linear", "fastsim"], npts=3, grid=(6, 6))
    assert set(timing) == {"linear", "fastsim"}
    for m, us in timing.items():
        assert us == pytest.approx(1.0, rel=1e-6), m


def test_help_and_input_errors_do_not_load_the_force_callback():
    # sim.coupling's numba kernels and cfuncs take about a minute to compile on a cold cache:
    # only commands that run need them, not the help or a refused input.
    code = ("import sys\nfrom sim import __main__ as cli\n"
            "try:\n    cli.main(['run', '--help'])\nexcept SystemExit:\n    pass\n"
            "cli.main(['run', 'no-such-scenario.toml'])\n"
            "print('sim.coupling' in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "False"
