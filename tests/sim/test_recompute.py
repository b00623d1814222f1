"""``python -m sim recompute``: cycle picking, the recomputation without feedback, comparison.csv
and its figures, on synthetic run directories (docs/run_folder.md)."""
from __future__ import annotations

import csv
import json
import math

import matplotlib.image as mpimg
import numpy as np
import pytest

import wheelrail
from sim import recompute
from tests.viz.test_rerun_log import L0, R0, V, synthetic_timeseries

INPUT_KEYS = ("a", "b", "fn", "xi", "eta", "phi")


def _write_run(d, conicity=0.4, n=100, summary=None, **kw):
    d.mkdir(parents=True, exist_ok=True)
    ts = synthetic_timeseries(n=n, conicity=conicity, **kw)
    np.savez_compressed(d / "timeseries.npz", **ts)
    (d / "summary.json").write_text(json.dumps({"conicity": conicity, "speed_kmh": 90.0,
                                                "mu": 0.3, "grid": [20, 20], **(summary or {})}))
    return ts


def test_cycle_is_one_klingel_period():
    """A decaying hunting motion at Klingel's wavelength (eq. 12 of the reference study,
    Lambda = 2 pi sqrt(r0 l / lambda)) starting at +3 mm: the first full cycle runs from the
    first up-crossing, at 3/4 of a period, to the next one, one period Lambda / V later.
    Noise of 1 % of the amplitude after the motion has died out starts no further cycle."""
    lam = 0.18
    period = 2 * math.pi * math.sqrt(R0 * L0 / lam) / V
    t = np.arange(0.0, 3.0, 0.005)
    y = 3e-3 * np.cos(2 * math.pi * t / period) * np.exp(-0.3 * t)
    t0, t1, how = recompute.pick_cycle(t, y)
    assert t0 == pytest.approx(0.75 * period, abs=2e-4)
    assert t1 - t0 == pytest.approx(period, abs=2e-4)
    assert "first full cycle" in how
    rng = np.random.default_rng(1)
    y2 = np.where(t < 0.75 * period, y, 0.0) + 3e-5 * rng.standard_normal(t.size)
    assert recompute.up_crossings(t, y2).size <= 1
    assert "whole record" in recompute.pick_cycle(t, y2)[2]


def test_comparison_csv_and_figures(tmp_path):
    run = tmp_path / "run"
    ts = _write_run(run)
    path = recompute.main(run, quiet=True)
    assert path == run / "comparison.csv"
    with open(path, newline="") as f:
        rd = csv.DictReader(f)
        assert tuple(rd.fieldnames) == recompute.COLUMNS
        rows = {r["method"]: {k: (v if k == "method" else float(v)) for k, v in r.items()} for r in rd}
    assert set(rows) == set(wheelrail.methods())
    meta = json.loads((run / "comparison.json").read_text())
    ref = meta["reference"]
    assert ref == ("exact" if "exact" in rows else "fastsim-elliptic")
    assert all(rows[ref][k] == 0.0 for k in recompute.COLUMNS[1:5])
    # the cycle: one Klingel period of the synthetic rear wheelset (phase 0.4 rad behind)
    period = 2 * math.pi * math.sqrt(R0 * L0 / 0.4) / V
    c0, c1 = meta["cycle_s"]
    assert c1 - c0 == pytest.approx(period, abs=2e-4)
    z = np.load(run / "comparison.npz")
    methods = list(z["methods"])
    assert np.all((z["t"] >= c0) & (z["t"] <= c1))
    np.testing.assert_array_equal(z["xi"], ts["xi"][z["steps"], 1, 1, 0])
    # forces are those of wheelrail.creep_forces at the recorded inputs (no feedback), and the
    # errors in the csv are max / RMS of their differences to the reference's
    for k in (0, len(z["t"]) // 2):
        args = [float(z[f][k]) for f in ("a", "b", "fn", "xi", "eta", "phi")]
        for m in ("fastsim", ref):
            r = wheelrail.creep_forces(*args, mu=0.3, method=m, grid=tuple(meta["grids"][m]))
            np.testing.assert_allclose(z["forces"][methods.index(m), k], [r.fx, r.fy, r.mz],
                                       rtol=1e-9, atol=1e-6)
    f = z["forces"]
    d = f[methods.index("fastsim")] - f[methods.index(ref)]
    assert rows["fastsim"]["fy_max_err_N"] == pytest.approx(np.max(np.abs(d[:, 1])), rel=1e-5)
    assert rows["fastsim"]["fx_rms_err_N"] == pytest.approx(np.sqrt(np.mean(d[:, 0] ** 2)), rel=1e-5)
    assert rows["fastsim"]["fy_max_err_N"] > 0
    assert all(r["us_per_call"] > 0 for r in rows.values())
    # the peak instant is the reference's largest |Fy|
    ipk = int(np.argmax(np.abs(f[methods.index(ref), :, 1])))
    assert meta["peak_fy"]["t_s"] == pytest.approx(float(z["t"][ipk]))
    for png in meta["figures"]:
        img = mpimg.imread(run / png)
        assert img.shape[0] > 300 and img.shape[1] > 600


def test_study_folder_and_summary(tmp_path):
    for lam in (0.18, 0.4):
        _write_run(tmp_path / f"study_cone_{lam}", conicity=lam, n=140)   # a full cycle at 0.18
    out = recompute.main(tmp_path, methods=["fastsim", "linear"], figures=False, quiet=True,
                         max_steps=12)
    assert out == tmp_path / "comparison_summary.md"
    text = out.read_text()
    assert "λ = 0.18" in text and "λ = 0.4" in text
    assert (tmp_path / "comparison_summary.png").exists()
    for lam in (0.18, 0.4):
        assert (tmp_path / f"study_cone_{lam}" / "comparison.csv").exists()


def test_an_extrapolated_reference_under_its_own_name(tmp_path):
    """name= and an extrapolated reference (the CLI's --name, --exact-grid, --extrapolate): the
    named files hold the exact solver's forces extrapolated from 8x8 and 16x16 (not its plain
    8x8 ones), the default files are not written, and the summary names the reference's grids."""
    run = tmp_path / "study_cone_0.4"
    _write_run(run, n=100)
    out = recompute.main(tmp_path, methods=["fastsim"], exact_grid=(8, 8), max_steps=6,
                         options={"exact": {"extrapolate": True}}, quiet=True, name="xref")
    assert out == tmp_path / "xref_summary.md"
    assert "exact 8×8/16×16 extrapolated" in out.read_text()
    assert not (run / "comparison.csv").exists() and (run / "xref.csv").exists()
    z = np.load(run / "xref.npz")
    k = len(z["t"]) // 2
    args = [float(z[f][k]) for f in INPUT_KEYS]
    kw = dict(mu=0.3, method="exact", grid=(8, 8))
    x = wheelrail.creep_forces(*args, extrapolate=True, **kw)
    plain = wheelrail.creep_forces(*args, **kw)
    ref = z["forces"][list(z["methods"]).index("exact"), k]
    np.testing.assert_allclose(ref, [x.fx, x.fy, x.mz], rtol=1e-9, atol=1e-6)
    assert abs(x.fy - plain.fy) > 10.0


def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="timeseries.npz"):
        recompute.main(tmp_path / "nowhere")
    run = tmp_path / "run"
    _write_run(run, n=30)
    with pytest.raises(ValueError, match="t1 > t0"):
        recompute.main(run, cycle=(0.1, 0.05), quiet=True)
    with pytest.raises(ValueError, match="registered"):
        recompute.main(run, methods=["no-such-method"], quiet=True)


@pytest.mark.validate
@pytest.mark.parametrize("family", ["study", "study_cone"])
def test_study_finding_fastsim_errs_most_at_highest_conicity(tmp_path, family):
    """The reference study's finding (sec. 6): FASTSIM's lateral-force difference to the exact
    theory over one hunting cycle is largest at the highest equivalent conicity (0.4), where
    spin is largest. Real runs of the study's scenes, 2 s (the first full cycle is the same as
    in the 10 s runs), right rear wheel. Held here: spin and the RMS error of Fy over the cycle
    are largest at 0.4 in both families (``study_*``: the profiles of ``make run``;
    ``study_cone_*``: exact cones); with cones also the max error of Fy, absolute and relative
    to the peak |Fy|. Not held, and recorded in docs/validation/comparison.md: on the
    profiles the max Fx error is largest at 0.18 (a half-saturated longitudinal creepage at a
    load peak, little spin)."""
    # the exact solver is always registered (tests/wheelrail/test_exact.py); a skip here would
    # hide the study's finding
    assert "exact" in wheelrail.methods()
    import pathlib

    from sim import runner, scenario

    here = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios"
    rows, phi, rel = {}, {}, {}
    for lam in ("0.05", "0.18", "0.40"):
        toml = here / f"{family}_{lam}.toml"
        assert toml.exists(), f"{toml} is absent (the study scenes ship in sim/scenarios)"
        scn = scenario.load(toml).replace(duration_s=2.0).validate()
        run = tmp_path / lam
        runner.run(scn, run)
        recompute.main(run, methods=["fastsim"], figures=False, quiet=True)
        meta = json.loads((run / "comparison.json").read_text())
        rows[lam] = next(r for r in meta["rows"] if r["method"] == "fastsim")
        phi[lam] = meta["max_abs_phi_per_m"]
        rel[lam] = meta["relative_max_err"]["fastsim"]["fy"]
    for lo in ("0.05", "0.18"):
        assert phi["0.40"] > phi[lo]
        assert rows["0.40"]["fy_rms_err_N"] > rows[lo]["fy_rms_err_N"]
        if family == "study_cone":
            assert rows["0.40"]["fy_max_err_N"] > rows[lo]["fy_max_err_N"]
            assert rel["0.40"] > rel[lo]


def test_auto_point_follows_the_loaded_contact(tmp_path):
    """On real profiles the right rear wheel's load moves from contact point 0 to point 1 as the
    wheelset shifts; "auto" takes per step the point with the larger fn, point 0 or 1 forces the
    choice."""
    run = tmp_path / "run"
    ts = _write_run(run)
    n = ts["t"].size
    half = np.arange(n) >= n // 2
    for k in INPUT_KEYS:
        ts[k][half, 1, 1, 1] = ts[k][half, 1, 1, 0] * (1.1 if k != "fn" else 1.0)
    ts["fn"][half, 1, 1, 0] = 0.0
    np.savez_compressed(run / "timeseries.npz", **ts)
    inp = recompute.cycle_inputs(ts, {}, contact=(1, 1, "auto"), cycle=(0.0, 1.0))
    assert set(inp["point"][inp["steps"] < n // 2]) == {0}
    assert set(inp["point"][inp["steps"] >= n // 2]) == {1}
    np.testing.assert_array_equal(inp["xi"], ts["xi"][inp["steps"], 1, 1, inp["point"]])
    only0 = recompute.cycle_inputs(ts, {}, contact=(1, 1, 0), cycle=(0.0, 1.0))
    assert np.all(only0["steps"] < n // 2)
    with pytest.raises(ValueError, match="contact point"):
        recompute.cycle_inputs(ts, {}, contact=(1, 1, 2))


def test_a_failing_step_is_left_out_and_reported(tmp_path, monkeypatch, capsys):
    """A method that fails at one step (e.g. a solver that does not converge) leaves NaN there;
    the errors use the steps where every method gave a result, and the failure is reported."""
    run = tmp_path / "run"
    _write_run(run, n=100)
    real = recompute.wheelrail.creep_forces
    calls = {"n": 0}

    def flaky(*args, method, **kw):
        if method == "linear":
            calls["n"] += 1
            if calls["n"] == 5:
                raise RuntimeError("did not converge (test)")
        return real(*args, method=method, **kw)

    monkeypatch.setattr(recompute.wheelrail, "creep_forces", flaky)
    recompute.main(run, methods=["fastsim", "linear"], figures=False)
    meta = json.loads((run / "comparison.json").read_text())
    assert meta["failures"]["linear"]["count"] == 1
    assert "did not converge" in capsys.readouterr().err
    z = np.load(run / "comparison.npz")
    f = z["forces"][list(z["methods"]).index("linear")]
    assert np.count_nonzero(np.isnan(f[:, 0])) == 1
    row = next(r for r in meta["rows"] if r["method"] == "linear")
    assert math.isfinite(row["fy_max_err_N"])


def test_a_failed_run_is_refused_without_a_full_cycle_and_its_status_recorded(tmp_path, capsys):
    """A run that stopped early (here "derailed" after 0.06 s, the review's case: 13 samples)
    holds no full hunting cycle: recompute refuses it (the study compares one cycle) and says
    why; forced, it compares the whole record and records the run's status. A failed run that
    does hold a full cycle is compared with a warning, its status recorded."""
    from sim import __main__ as cli
    failed = {"status": "derailed", "status_reason": "a wheelset off both rails for > 50 ms"}
    short = tmp_path / "short"
    _write_run(short, n=13, summary=failed)
    with pytest.raises(ValueError, match="less than one full hunting cycle"):
        recompute.main(short, methods=["linear"], figures=False, quiet=True)
    err = capsys.readouterr().err
    assert "warning" in err and "derailed" in err
    assert not (short / "comparison.csv").exists()
    assert cli.main(["recompute", str(short)]) == 2                      # CLI: one-line error
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("error:")
    recompute.main(short, methods=["linear"], figures=False, quiet=True, force=True)
    meta = json.loads((short / "comparison.json").read_text())
    assert meta["run_status"] == "derailed" and meta["forced_whole_record"] is True
    assert "whole record" in meta["cycle_how"] and "derailed" in meta["run_note"]
    full = tmp_path / "full"
    _write_run(full, n=100, summary=failed)
    recompute.main(full, methods=["linear"], figures=False, quiet=True)
    meta = json.loads((full / "comparison.json").read_text())
    assert meta["run_status"] == "derailed" and meta["forced_whole_record"] is False
    assert "derailed" in capsys.readouterr().err
