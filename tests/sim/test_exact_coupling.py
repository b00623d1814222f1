"""Method "exact" in the vehicle's callback (Kalker's variational theory, wheelrail.exact).

Reference: Kalker's linear theory (eq. 5 of the reference study; coefficients from Kalker's
Table E.3 via wheelrail.kalker), the small-creepage limit of the exact theory.
"""
from __future__ import annotations

import math
import pathlib

import mujoco
import numpy as np
import pytest

from sim import coupling, runner, scenario
from models.two_axle import builder
from wheelrail.exact import _ladder as _LD
from wheelrail.exact import _workspace as _WK
from wheelrail.kernels import exact_totals, linear_totals

# single wheelset on the 0.05 cone at 36 km/h, 2 mm offset: spin |phi| ~ 0.1 1/m and creepages
# ~1e-5; mu = 2 keeps |F| / (mu fn) below 2.5 % (the linear regime) so the exact theory's only
# departure from Kalker's linear theory is its grid error (and < 1 % of saturation, below).
# TANG's max-step test alone (exact_ftol 0): these tests hold the warm solves to cold ones at
# 1e-6 mu fn; the scenes' default force-step test has tests of its own below.
SCN = scenario.Scenario(name="exact", options=builder.Options(vehicle="wheelset", timestep=2.5e-4),
                        profiles="cone", conicity=0.05, speed_kmh=36.0, y0_m=0.002, method="exact",
                        grid=(12, 12), mu=2.0, duration_s=0.05, log_dt_s=0.005, exact_ftol=0.0)
FIELDS = ("a", "b", "fn", "xi", "eta", "phi", "fx", "fy", "mz")


def _run(scn):
    sim = runner.prepare(scn.validate())
    with coupling.installed():
        ser, status, why = runner.simulate(sim, scn.duration_s, record=False)
    return sim, ser, status, why


@pytest.fixture(scope="module")
def exact_run():
    return _run(SCN)


def test_exact_run_finishes_and_uses_the_exact_solver(exact_run):
    sim, ser, status, why = exact_run
    assert status == "ok", why
    assert ser["t"][-1] == pytest.approx(SCN.duration_s)
    G = sim.data.userdata[coupling.H_G]
    nu = sim.data.userdata[coupling.H_NU]
    for i in (1, len(ser["t"]) // 2, len(ser["t"]) - 1):
        for s in range(2):
            a, b, fn, xi, eta, phi, fx, fy, mz = (float(ser[f][i, 0, s, 0]) for f in FIELDS)
            # the logged forces are the callback's own warm solve at the logged state (it serves
            # the next step's first stage: test_the_log_is_the_first_stages_solve), the discrete
            # solution to the solver's tolerance: within 1e-6 mu fn of the stateless kernel's at
            # the logged inputs (the bench's stopping-test study: <= 2e-7 mu fn)
            ref = exact_totals(a, b, fn, xi, eta, phi, SCN.mu, G, nu, 12, 12)
            scale = SCN.mu * fn
            assert abs(fx - ref[0]) < 1e-6 * scale and abs(fy - ref[1]) < 1e-6 * scale
            assert abs(mz - ref[2]) < 1e-6 * scale * math.sqrt(a * b)


def test_exact_forces_tend_to_kalker_linear_theory(exact_run):
    # Small creepage: the exact theory equals Kalker's linear theory up to its grid error, which
    # is first order in the element size (upwind difference; docs/validation/exact.md, observed
    # orders ~1). Measured here: 12x12 within 6-10 % of linear theory, 24x24 within 3-5 %
    # (halved: order 1). The Richardson extrapolation 2 F(24) - F(12) must then match Kalker
    # within 2 %: the converged exact coefficients agree with Table E.3 within 1 % for
    # a/b = 0.1 ... 2 (exact.md), plus saturation, about |F| / (3 mu fn) < 0.8 % here.
    # (Mz is not compared: its spin part C33 converges slowly on coarse grids, exact.md.)
    sim, ser, status, why = exact_run
    G = sim.data.userdata[coupling.H_G]
    nu = sim.data.userdata[coupling.H_NU]
    worst12 = 0.0
    for i in (1, len(ser["t"]) - 1):
        for s in range(2):
            a, b, fn, xi, eta, phi, fx, fy, mz = (float(ser[f][i, 0, s, 0]) for f in FIELDS)
            assert max(abs(fx), abs(fy)) < 0.025 * SCN.mu * fn          # linear regime
            lin = linear_totals(a, b, xi, eta, phi, G, nu)
            f24 = exact_totals(a, b, fn, xi, eta, phi, SCN.mu, G, nu, 24, 24)
            for j, f12 in enumerate((fx, fy)):
                err12 = abs(f12 - lin[j]) / abs(lin[j])
                err24 = abs(f24[j] - lin[j]) / abs(lin[j])
                worst12 = max(worst12, err12)
                assert err12 < 0.12
                assert err24 < 0.7 * err12                               # converging
                assert abs(2 * f24[j] - f12 - lin[j]) < 0.02 * abs(lin[j])
    assert worst12 > 0.0


def test_exact_run_follows_the_linear_run(exact_run):
    # same motion as with Kalker's linear law: the lateral drift over 0.05 s differs by less
    # than the 12x12 grid error of the forces (< 12 %, above) of that drift
    _, ser, _, _ = exact_run
    _, lin, status, why = _run(SCN.replace(method="linear"))
    assert status == "ok", why
    drift = np.max(np.abs(lin["wheelset_y"][:, 0] - SCN.y0_m))
    assert drift > 1e-6
    assert np.max(np.abs(ser["wheelset_y"][:, 0] - lin["wheelset_y"][:, 0])) < 0.12 * drift


def test_the_log_is_the_first_stages_solve():
    # The runner's log solves each logged state warm from the callback's workspaces and hands
    # the forces to the next step's first stage (sim.coupling.kernel.memo_take): the run makes
    # the solves plain stepping makes, no more (its trajectory bit for bit, one evaluation a
    # logged sample in place of a first stage: 4 nstep + 1 calls), and logging costs no solve.
    scn = SCN.replace(duration_s=0.05).validate()
    sim = runner.prepare(scn)
    assert sim.data.userdata[coupling.H_OFF_MEMO] > 0
    with coupling.installed():
        ser, status, why = runner.simulate(sim, scn.duration_s, record=False)
    assert status == "ok", why
    nstep = int(round(sim.data.time / sim.model.opt.timestep))
    bare = runner.prepare(scn)
    with coupling.installed():
        mujoco.mj_step(bare.model, bare.data, nstep=nstep)
    assert np.array_equal(sim.data.qpos, bare.data.qpos)
    assert len(ser["t"]) > 10
    assert sim.data.userdata[coupling.H_NCALL] == 4 * nstep + 1 == bare.data.userdata[coupling.H_NCALL] + 1


def test_non_converged_exact_solve_stops_the_run_with_a_reason():
    # A friction coefficient of NaN (which pack() would refuse) makes the exact iteration fail:
    # the kernel returns NaN by contract. The run must stop at once as "diverged", name the
    # solver and the time, keep what it logged, and never push NaN into the state.
    scn = SCN.replace(duration_s=0.01, log_dt_s=0.005).validate()
    sim = runner.prepare(scn)
    sim.data.userdata[coupling.H_MU] = math.nan
    with coupling.installed():
        ser, status, why = runner.simulate(sim, scn.duration_s, record=False)
    assert status == "diverged"
    assert "exact solver did not converge at t = " in why and "wheelset 0" in why
    f = coupling.failure(sim.data.userdata)
    assert f is not None and f["method"] == "exact" and f["fn"] > 0.0
    assert len(ser["t"]) >= 1 and np.all(np.isfinite(ser["wheelset_y"][:, 0]))
    assert np.all(np.isfinite(sim.data.qpos)) and np.all(np.isfinite(sim.data.qvel))
    assert np.isnan(ser["fy"][-1, 0, :, 0]).all()            # the failed forces are marked


def test_non_finite_force_of_any_method_is_caught():
    # (a shear modulus of NaN, which pack() never writes, makes FASTSIM's forces NaN)
    scn = SCN.replace(method="fastsim", duration_s=0.01, log_dt_s=0.005).validate()
    sim = runner.prepare(scn)
    sim.data.userdata[coupling.H_G] = math.nan
    with coupling.installed():
        ser, status, why = runner.simulate(sim, scn.duration_s, record=False)
    assert status == "diverged" and "'fastsim' returned a non-finite force" in why
    assert np.all(np.isfinite(sim.data.qpos))


def _step_and_compare(sim, nstep, every):
    """Step one at a time; every ``every`` steps compare the callback's own last evaluation (the
    warm-started solve of RK4's last stage, read from the out block before any logging call)
    with a cold stateless solve at the same inputs. Returns the worst difference in mu fn."""
    G = sim.data.userdata[coupling.H_G]
    nu = sim.data.userdata[coupling.H_NU]
    mx, my = SCN.grid
    worst = 0.0
    n = 0
    for i in range(nstep):
        mujoco.mj_step(sim.model, sim.data)
        if (i + 1) % every:
            continue
        out = coupling.outputs(sim.data.userdata)
        for s in range(2):
            o = out[0, s, 0]
            fn = o[coupling.O_FN]
            assert fn > 0.0
            ref = exact_totals(o[coupling.O_A], o[coupling.O_B], fn, o[coupling.O_XI],
                               o[coupling.O_ETA], o[coupling.O_PHI], SCN.mu, G, nu, mx, my)
            got = (o[coupling.O_FX], o[coupling.O_FY], o[coupling.O_MZ])
            d = max(abs(got[0] - ref[0]), abs(got[1] - ref[1]),
                    abs(got[2] - ref[2]) / math.sqrt(o[coupling.O_A] * o[coupling.O_B]))
            worst = max(worst, d / (SCN.mu * fn))
            n += 1
    assert n > 0
    return worst


def test_warm_started_callback_solves_match_cold_solves():
    # The callback warm-starts each contact from its last solution (wheelrail.kernels.
    # exact_totals_ws; state in mjData.userdata). Both solves stop on the same test (TANG max
    # step 1e-6 of mu p_max), so they are the same discrete solution to the solver's tolerance:
    # the bench's stopping-test study (BENCHMARKS.md, "Exact theory") measures force errors of
    # cold, warm and ramp solves of at most ~2e-7 mu fn against a 1e-10 solve; allow 1e-6.
    # A warm solve that stops too early (e.g. accepting its start, the last call's solution)
    # shows as errors of the size of the force change between calls. Starting from another
    # contact's state would still converge to the right forces (the start only costs
    # iterations), so the slot bookkeeping is checked separately below.
    sim = runner.prepare(SCN.validate())
    assert sim.data.userdata[coupling.H_XWARM] == 1.0 and sim.data.userdata[coupling.H_OFF_XWS] > 0
    with coupling.installed():
        worst = _step_and_compare(sim, 120, 10)
    assert worst < 1e-6
    # the workspaces of the two loaded contacts were really used: each holds a pressure and
    # has counted its solves (state[4], the predictor's stored solves); the others stay empty
    mx, my = SCN.grid
    used = []
    for slot in range(coupling.XWS_SLOTS):
        pn, px, py, DX, DF, Mt, state, W = coupling._xws(sim.data.userdata, slot, mx, my)
        used.append(bool(pn.sum() > 0.0 and state[4] >= 1))
        if used[-1]:
            # its tables and pressure came from the element-ratio ladder kept in the userdata
            # (wheelrail.exact._ladder): at least a stencil of solved rungs
            L = _WK.ladder_of(W, mx, my)
            assert L.size > 0
            rungs = [_LD.rung_views(L, s, mx, my)[0] for s in range(_LD.LADDER_SLOTS)]
            assert sum(h[4] == 1.0 for h in rungs) >= _LD.STENCIL
    assert used == [slot in (0, 3) for slot in range(coupling.XWS_SLOTS)]   # (w=0, s=0/1, k=0)


def test_warm_started_run_is_reproducible_and_follows_the_cold_run():
    # The warm-start state is part of the mjData (zeroed by pack): two runs from prepare() are
    # bit-identical. Against a stateless run (exact_warm=False) the forces differ within the
    # solver tolerance (above: < 1e-6 mu fn, i.e. < 4e-5 of the forces here, |F| < 0.025 mu fn),
    # so the lateral motion may differ by no more than that share of its drift; 1e-4 allowed.
    scn = SCN.replace(duration_s=0.03, log_dt_s=0.005).validate()
    runs = [_run(scn) for _ in range(2)]
    for r in runs:
        assert r[2] == "ok", r[3]
    np.testing.assert_array_equal(runs[0][1]["wheelset_y"], runs[1][1]["wheelset_y"])
    np.testing.assert_array_equal(runs[0][1]["fy"], runs[1][1]["fy"])
    sim = runner.prepare(scn)
    sim.data.userdata[coupling.H_XWARM] = 0.0
    with coupling.installed():
        cold, status, why = runner.simulate(sim, scn.duration_s, record=False)
    assert status == "ok", why
    y_w = runs[0][1]["wheelset_y"][:, 0]
    y_c = cold["wheelset_y"][:, 0]
    drift = np.max(np.abs(y_c - scn.y0_m))
    assert drift > 1e-7
    assert np.max(np.abs(y_w - y_c)) < 1e-4 * drift


def test_force_step_test_bounds_the_error_and_saves_iterations():
    # exact_ftol adds TANG's force-step stopping test (stop also when a step changes the force
    # by <= ftol mu fn). The bench's stopping-test study (BENCHMARKS.md, "Exact theory") measures
    # the force error of solves at 20x20 as at most 1.6e-5 mu fn at ftol 1e-4 (2e-7 mu fn at
    # the max-step test alone); the error left after a step of force change <= ftol is below
    # ftol where the iteration contracts by < 0.5 a step (about 0.45: exact.md, Speed), and the
    # returned Anderson iterate of that step lies within the step's size of it and closer to the
    # solution (the study's errors fall to a fifth of ftol). So the
    # callback's own solves at ftol 1e-4 must stay within 1e-4 mu fn of cold solves to the
    # max-step test, and they must stop earlier on the same steps
    # (TANG's iterations of the last solve, state[8], summed over the compared calls).
    def iterations_and_error(ftol):
        sim = runner.prepare(SCN.replace(exact_ftol=ftol).validate())
        assert sim.data.userdata[coupling.H_XFTOL] == ftol
        mx, my = SCN.grid
        its = 0
        worst = 0.0
        with coupling.installed():
            for _ in range(8):
                worst = max(worst, _step_and_compare(sim, 10, 10))
                for slot in (0, 3):
                    its += coupling._xws(sim.data.userdata, slot, mx, my)[6][8]
        return its, worst

    its0, err0 = iterations_and_error(0.0)
    its1, err1 = iterations_and_error(1e-4)
    assert err0 < 1e-6 and err1 < 1e-4
    assert its1 < its0


def test_force_step_test_is_checked():
    for bad in (-1e-6, 2e-3, math.nan):
        with pytest.raises(ValueError, match=r"exact_ftol must be in \[0, 0.001\]"):
            SCN.replace(exact_ftol=bad).validate()
    with pytest.raises(ValueError, match="applies to method 'exact' only"):
        SCN.replace(method="fastsim", exact_ftol=1e-4).validate()


def test_force_step_test_is_the_default_of_method_exact_only():
    # a scene that does not set exact_ftol runs the exact solver at EXACT_FTOL_DEFAULT (1e-4 mu fn)
    # and reports it; the other methods have no such test (0 in the userdata, null reported)
    scn = SCN.replace(exact_ftol=None).validate()
    assert scn.exact_ftol_used == coupling.EXACT_FTOL_DEFAULT == 1e-4
    sim = runner.prepare(scn)
    assert sim.data.userdata[coupling.H_XFTOL] == 1e-4
    assert runner.prepare(SCN).data.userdata[coupling.H_XFTOL] == 0.0
    fs = SCN.replace(method="fastsim", exact_ftol=None).validate()
    assert fs.exact_ftol_used == 0.0
    assert runner.prepare(fs).data.userdata[coupling.H_XFTOL] == 0.0
    s, _ = runner.run(scn.replace(duration_s=0.01), None, record=False)
    assert s["exact_ftol"] == 1e-4


STUDY = sorted(p.stem for p in (pathlib.Path(__file__).resolve().parents[2] / "sim" /
                                "scenarios").glob("study_*.toml"))


def test_the_default_force_step_check_covers_the_six_study_scenes():
    assert STUDY == ["study_0.05", "study_0.18", "study_0.40", "study_cone_0.05",
                     "study_cone_0.18", "study_cone_0.40"]


@pytest.mark.validate
@pytest.mark.parametrize("name", STUDY)
def test_force_step_test_moves_no_reported_result(name):
    # each study scene with the exact solver in the loop (20x20), 10 s at its shipped step: the
    # default force-step test (exact_ftol 1e-4) against the max-step test alone, held to the
    # shipped-step criterion (tests/sim/test_shipped_step.py): the same status and verdict, the
    # growth rate within 2 % or 0.005 1/s, the frequency within 0.5 %, the end amplitude within 1 %.
    scn = scenario.load(pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" /
                        f"{name}.toml").replace(method="exact").validate()
    assert scn.exact_ftol is None and scn.exact_ftol_used == 1e-4
    s1, _ = runner.run(scn, None, record=False)
    s0, _ = runner.run(scn.replace(exact_ftol=0.0).validate(), None, record=False)
    assert s1["exact_ftol"] == 1e-4 and s0["exact_ftol"] == 0.0
    assert s0["status"] == s1["status"] == "ok"
    assert s0["verdict"] == s1["verdict"]
    g0, g1 = s0["growth_rate_per_s"], s1["growth_rate_per_s"]
    assert abs(g1 - g0) <= max(0.02 * abs(g0), 0.005), (g0, g1)
    assert s1["frequency_hz"] == pytest.approx(s0["frequency_hz"], rel=5e-3)
    a0, a1 = s0["final_amplitude_m"], s1["final_amplitude_m"]
    assert abs(a1 - a0) <= 0.01 * a0, (a0, a1)
    print(name, "exact_ftol 0 / 1e-4: growth", g0, g1, "frequency", s0["frequency_hz"],
          s1["frequency_hz"], "amplitude", a0, a1, "x real time", s0["realtime_factor"],
          s1["realtime_factor"])
