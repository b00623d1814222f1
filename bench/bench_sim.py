"""Vehicle simulation speed: wall time per simulated second, split into MuJoCo, geometry, creep.

Scene: the study's two-axle vehicle, cone 0.4, 90 km/h, hunting from 3 mm (four tread
contacts loaded). For each creep method and two integrator set-ups the total wall time per
simulated second is measured by stepping without logging (``mj_step(nstep=...)``, JIT warm-up
and 0.1 s of run-in excluded, median of 3). The callback's share is measured by timing the
same kernel in a compiled loop at the run's final state: once with method "none" (contact
geometry, penetration, Hertz: "geometry") and once with the method ("creep" = difference),
times the evaluations per simulated second (4 per step with RK4, 1 with Euler).
"MuJoCo step" is the rest. The exact solver warm-starts every contact from its last solution
(state in the run's userdata, ``coupling.pack(exact_warm=True)``, the default): a loop of calls
at one state would converge at once, so its split is taken the other way round: "creep forces"
= wall minus the FASTSIM row's MuJoCo step and geometry at the same set-up (marked †). One row
repeats RK4 1 ms with ``exact_warm=False`` (every call from zero), side by side. The exact rows run
TANG's max-step test alone (``exact_ftol`` 0, the warm and the cold solves at one tolerance; the
scenes' default force-step test is timed in bench_scenes); the replay below runs both.

A replay (:func:`replay_table`) records the exact solver's calls of the first 0.6 s (20x20; 0.3 s on 40x40) of the RK4 1 ms run,
and of the first 0.45 s of study_0.40 and study_0.18 at their shipped step and of 0.45 s of study_0.40's limit
cycle (from 8 s), and solves them again without MuJoCo,
at the max-step test and at the time loop's default force-step test: time per call and TANG
iterations by RK stage and by whether the contact's load is changing.

A second table (:func:`options_table`) times MuJoCo's numerical options on the same scene, in the
physical-link build at RK4 0.5 ms (the largest step its loops allow): each option set is applied to the built model, all sets are stepped side by side (1 s
simulated per round, best of the rounds), and the growth rate of a 1.5 s run is compared with
the model's own options (the study behind models/two_axle/README.md, "Numerical options").
"""
from __future__ import annotations

import math
import pathlib
import statistics
import time

import mujoco
import numpy as np
from numba import njit

from sim import coupling, runner, scenario
from sim import suspension as _susp
from wheelrail import kernels as _xk

SCN = pathlib.Path(__file__).resolve().parents[1] / "sim" / "scenarios" / "study_cone_0.40.toml"
#: integrators and steps within the scenario bound (RK4 <= 2 ms, Euler <= 0.5 ms: sim.scenario.MAX_DT_S);
#: RK4 2 ms is the step the scene ships with
SETUPS = (("RK4", 2.5e-4), ("RK4", 5e-4), ("RK4", 1e-3), ("RK4", 2e-3), ("Euler", 2.5e-4), ("Euler", 5e-4))
#: the physical-link build's largest step: its loops' constraint timescale (1 ms) must be >= 2 dt
LINKS_MAX_DT = 5e-4
SIM_S = 1.0


@njit   # not cached: see _replay
def _loop(qpos, qvel, qfrc, ud, n):
    s = 0
    for _ in range(n):
        s += coupling.kernel(qpos, qvel, qfrc, ud, False)
    return s


def _kernel_us(d, method_id: int, n: int = 2000) -> float:
    ud = d.userdata.copy()
    ud[coupling.H_METHOD] = method_id
    qfrc = np.zeros(d.qvel.shape[0])
    _loop(d.qpos, d.qvel, qfrc, ud, 10)
    best = []
    for _ in range(3):
        t0 = time.perf_counter()
        _loop(d.qpos, d.qvel, qfrc, ud, n)
        best.append((time.perf_counter() - t0) / n)
    return 1e6 * statistics.median(best)


@njit   # not cached: see _replay
def _susp_loop(qpos, qvel, qfrc, act, ud, off, n):
    for _ in range(n):
        _susp.kernel(qpos, qvel, qfrc, act, ud, off)
    return qfrc[0]


def _suspension_us(d, n: int = 2000) -> float:
    """One evaluation of the suspension elements (0 for the physical-link build)."""
    off = int(d.userdata[coupling.H_OFF_SUSP])
    if off <= 0:
        return 0.0
    ud = d.userdata.copy()
    qfrc = np.zeros(d.qvel.shape[0])
    act = d.act.copy()
    _susp_loop(d.qpos, d.qvel, qfrc, act, ud, off, 10)
    best = []
    for _ in range(3):
        t0 = time.perf_counter()
        _susp_loop(d.qpos, d.qvel, qfrc, act, ud, off, n)
        best.append((time.perf_counter() - t0) / n)
    return 1e6 * statistics.median(best)


def measure(method: str, integrator: str, dt: float, grid=(20, 20), exact_warm: bool = True,
            suspension: str = "elements") -> dict:
    scn = scenario.load(SCN).replace(method=method, integrator=integrator, timestep=dt, grid=grid,
                                     suspension=suspension,
                                     exact_ftol=0.0 if method == "exact" else None).validate()
    walls = []
    for rep in range(3):
        sim = runner.prepare(scn)
        m, d = sim.model, sim.data
        if method == "exact":
            d.userdata[coupling.H_XWARM] = 1.0 if exact_warm else 0.0
        with coupling.installed():
            mujoco.mj_step(m, d, nstep=int(0.1 / dt))
            n = int(SIM_S / dt)
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=n)
            walls.append((time.perf_counter() - t0) / (n * dt))
        ok = bool(np.all(np.isfinite(d.qpos))) and d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0
    wall = statistics.median(walls)
    evals = (4 if integrator == "RK4" else 1) / dt
    geo = _kernel_us(d, 0) * 1e-6 * evals
    # (the warm-started exact rows are split against the FASTSIM row in run(): a loop of cold
    # calls at one state would time the wrong thing, so it is not run for them)
    warm_exact = method == "exact" and exact_warm
    tot = geo if warm_exact else _kernel_us(d, coupling.METHODS[method]) * 1e-6 * evals
    sus = _suspension_us(d) * 1e-6 * evals
    acc = runner.run(scn.replace(duration_s=1.5).validate(), None, record=False)[0]
    label = method if method != "exact" or exact_warm else "exact (cold start)"
    if suspension != "elements":
        label += f" ({suspension} build)"
    return {"method": label, "integrator": integrator, "dt": dt, "wall_per_sim_s": wall,
            "suspension": sus, "build": suspension,
            "growth_rate_per_s": acc["growth_rate_per_s"] if acc["status"] == "ok" else None,
            "status": acc["status"],
            # warm exact: no split here (nan) until run() takes it from the FASTSIM row
            "mujoco": math.nan if warm_exact else max(wall - tot - sus, 0.0), "geometry": geo,
            "creep": math.nan if warm_exact else max(tot - geo, 0.0),
            "realtime_factor": 1.0 / wall, "finite": ok}


D = mujoco.mjtDisableBit
# (label, changes to mjModel.opt); "builder" = the options models/two_axle/builder.py sets
OPTION_SETS = (
    ("builder (Newton, dense, warm start, islands off)", {}),
    ("islands on", {"enable": D.mjDSBL_ISLAND}),
    ("equality solimp 0.99/0.999 (stiffer link loops)", {"eq_solimp": (0.99, 0.999, 0.001, 0.5, 2.0)}),
    ("Newton iterations = 1", {"iterations": 1}),
    ("jacobian sparse", {"jacobian": mujoco.mjtJacobian.mjJAC_SPARSE}),
    ("warm start off", {"disable": D.mjDSBL_WARMSTART}),
    ("CG", {"solver": mujoco.mjtSolver.mjSOL_CG}),
    ("PGS", {"solver": mujoco.mjtSolver.mjSOL_PGS}),
)


def _apply(m, changes: dict) -> None:
    for k, v in changes.items():
        if k == "eq_solimp":
            m.eq_solimp[:] = v
        elif k == "disable":
            m.opt.disableflags |= int(v)
        elif k == "enable":
            m.opt.disableflags &= ~int(v)
        else:
            setattr(m.opt, k, int(v) if not isinstance(v, float) else v)


def options_table(dt: float = 5e-4, rounds: int = 5) -> list[str]:
    # the physical-link build: its loop constraints are what these options act on
    scn = scenario.load(SCN).replace(method="fastsim", integrator="RK4", timestep=dt, grid=(20, 20),
                                     suspension="links").validate()
    sims = []
    for label, ch in OPTION_SETS:
        sim = runner.prepare(scn)
        _apply(sim.model, ch)
        mujoco.mj_forward(sim.model, sim.data)
        sims.append((label, ch, sim))
    best = {label: math.inf for label, _, _ in sims}
    niter = {}
    n = int(SIM_S / dt)
    with coupling.installed():
        for _, _, sim in sims:
            mujoco.mj_step(sim.model, sim.data, nstep=int(0.1 / dt))
        for _ in range(rounds):
            for label, _, sim in sims:
                t0 = time.perf_counter()
                mujoco.mj_step(sim.model, sim.data, nstep=n)
                best[label] = min(best[label], (time.perf_counter() - t0) / n)
        for label, _, sim in sims:
            it = []
            for _ in range(50):
                mujoco.mj_step(sim.model, sim.data)
                it.append(int(sim.data.solver_niter[0]))
            niter[label] = float(np.mean(it))
        kern = 1e-6 * _kernel_us(sims[0][2].data, coupling.METHODS["fastsim"])
        growth = {}
        for label, ch, _ in sims:
            sim = runner.prepare(scn)
            _apply(sim.model, ch)
            mujoco.mj_forward(sim.model, sim.data)
            ser, status, why = runner.simulate(sim, 1.5, record=False)
            growth[label] = runner.summarize(sim, ser, status, why, 0.0)["growth_rate_per_s"] if status == "ok" else math.nan
    g0 = growth[OPTION_SETS[0][0]]
    out = [f"\nMuJoCo's numerical options, same scene, RK4 {1e3 * dt:g} ms (best of {rounds} x {SIM_S:g} s "
           "simulated, side by side; MuJoCo = step minus 4 callback evaluations; growth rate of a "
           "1.5 s run against the builder's options; models/two_axle/README.md lists the builder's options):\n",
           "| option set | us / step | MuJoCo us / step | x real time | solver iterations per stage | growth rate vs builder |",
           "|---|---|---|---|---|---|"]
    for label, _, _ in sims:
        st = best[label]
        g = growth[label]
        acc = f"{100 * (g / g0 - 1):+.2f} %" if math.isfinite(g) and g0 else "n/a"
        out.append(f"| {label} | {1e6 * st:.0f} | {1e6 * (st - 4 * kern):.0f} | {dt / st:.1f} | "
                   f"{niter[label]:.2f} | {acc} |")
    return out


# Not cached (unlike kernels): numba's cache of a caller does not notice changes in its callees'
# files, and a benchmark must time the current kernels.
@njit
def _replay(X, mu, G, nu, m, its, F, ftol=0.0):
    """Solve the recorded contact inputs X[contact, call] = (a, b, fn, xi, eta, phi) in call
    order through ``exact_totals_ws`` (force-step test ``ftol``), one workspace per contact, as
    the callback does (which does not call the solver for an unloaded contact and keeps its
    workspace for the contact's next load); the TANG iterations of every loaded call (workspace
    counter 8; -1 unloaded) into ``its``, its (fx, fy) into ``F``."""
    nc, n, _ = X.shape
    ws = []
    for c in range(nc):
        ws.append((np.zeros((m, m)), np.zeros((m, m)), np.zeros((m, m)),
                   _xk.new_workspace(m, m, _xk.TOTALS_MEMORY)))
    s = 0.0
    for t in range(n):
        for c in range(nc):
            if not X[c, t, 2] > 0.0:
                its[c, t] = -1         # (F stays as the caller made it: zeros)
                continue
            pn, px, py, w5 = ws[c]
            DX, DF, Mt, st, W = w5
            fx, fy, mz = _xk.exact_totals_ws(X[c, t, 0], X[c, t, 1], X[c, t, 2], X[c, t, 3],
                                           X[c, t, 4], X[c, t, 5], mu, G, nu, m, m, pn, px, py,
                                           DX, DF, Mt, st, W, ftol)
            its[c, t] = st[8]
            F[c, t, 0] = fx
            F[c, t, 1] = fy
            s += fx
    return s


#: a call whose contact's normal load differs from its previous call's by more than this
#: fraction (or that follows no loaded call): the replay's "load changing" calls
LOAD_STEP = 0.01


def _replay_row(sim_s: float, dt: float | None, grid: int, path=SCN, ftols=(0.0,),
                t0: float = 0.0) -> list[dict]:
    """Record the exact solver's calls of the ``sim_s`` from ``t0`` of the RK4 run of scene
    ``path`` on ``grid`` x ``grid`` (step ``dt``, None: the scene's own; the max-step test) and
    replay them (median of 3; from empty workspaces) at each force-step test of ``ftols`` (0:
    the max-step test alone): a row each with the time per call, TANG iterations per call, by
    RK stage, and in the calls whose load changed by more than ``LOAD_STEP`` since the
    contact's last call against the others."""
    scn = scenario.load(path).replace(method="exact", integrator="RK4", grid=(grid, grid),
                                      exact_ftol=0.0)      # the max-step test's calls
    if dt is not None:
        scn = scn.replace(timestep=dt)
    scn = scn.validate()
    dt = scn.options.timestep
    coupling.load_callback()      # before the recording callback is installed: it steps a model
    sim = runner.prepare(scn)
    m, d = sim.model, sim.data
    rec = []
    recording = [False]
    off = int(d.userdata[coupling.H_OFF_SUSP])

    def cb(m_, d_):   # the installed callback's work, plus a copy of the contact inputs
        # (the table's two points and the hidden third point of every wheel)
        coupling.kernel(d_.qpos, d_.qvel, d_.qfrc_passive, d_.userdata, True)
        if off > 0:
            _susp.kernel(d_.qpos, d_.qvel, d_.qfrc_passive, d_.act, d_.userdata, off)
        if recording[0]:
            rec.append(np.concatenate((
                coupling.outputs(d_.userdata)[:, :, :, :6].reshape(-1, 6),
                coupling.hidden_outputs(d_.userdata)[:, :, :6].reshape(-1, 6))))

    mujoco.set_mjcb_passive(cb)
    mujoco.set_mjcb_act_dyn(coupling._act_dyn_cb.ctypes)     # the friction states' rates
    try:
        n0 = int(round(t0 / dt))
        if n0 > 0:
            mujoco.mj_step(m, d, nstep=n0)
        recording[0] = True       # from a step's first RK stage on
        mujoco.mj_step(m, d, nstep=int(round(sim_s / dt)))
    finally:
        mujoco.set_mjcb_passive(None)
        mujoco.set_mjcb_act_dyn(None)
    R = np.array(rec)                                    # (call, contact slot, field)
    X = np.ascontiguousarray(np.moveaxis(R, 1, 0))
    X = X[(X[:, :, 2] > 0.0).any(axis=1)]
    ud = d.userdata
    args = (float(ud[coupling.H_MU]), float(ud[coupling.H_G]), float(ud[coupling.H_NU]), grid)
    rows = [_replay_stats(X, args, ftol, path.stem, dt, grid, sim_s) | {"t0": t0} for ftol in ftols]
    # each row's largest force difference from the first row's solves (ftols[0] = 0: the
    # max-step test), in mu fn of the call
    loaded = X[:, :, 2] > 0.0
    scale = args[0] * X[:, :, 2][loaded]
    ref = rows[0]["F"]
    for r in rows:
        r["ferr"] = float(np.max(np.abs(r["F"] - ref)[loaded] / scale[:, None]))
    for r in rows:
        del r["F"]
    return rows


def _replay_stats(X, args, ftol, scene, dt, grid, sim_s) -> dict:
    """One row of :func:`_replay_row`: the recorded calls ``X`` replayed at ``ftol``."""
    its = np.zeros(X.shape[:2], dtype=np.int64)
    F = np.zeros(X.shape[:2] + (2,))
    _replay(X[:, :4], *args, its[:, :4], F[:, :4], ftol)  # JIT warm-up, not timed
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        _replay(X, *args, its, F, ftol)
        times.append(time.perf_counter() - t0)
    loaded = its >= 0
    ncall = int(loaded.sum())
    fixed, per_it = _split_per_call(X, *args, ftol)
    fn = X[:, :, 2]
    prev = np.zeros_like(fn)
    prev[:, 1:] = fn[:, :-1]
    moving = loaded & ((prev <= 0.0) | (np.abs(fn - prev) > LOAD_STEP * fn))
    steady = loaded & ~moving
    return {"scene": scene, "ftol": ftol, "dt": dt, "grid": grid, "sim_s": sim_s, "calls": ncall,
            "contacts": X.shape[0], "us": 1e6 * statistics.median(times) / ncall,
            "its": float(its[loaded].mean()),
            "stage": [float(its[:, k::4][loaded[:, k::4]].mean()) for k in range(4)],
            "moving": float(moving.sum() / ncall),
            "its_moving": float(its[moving].mean()) if moving.any() else math.nan,
            "its_steady": float(its[steady].mean()) if steady.any() else math.nan,
            "fixed_us": fixed, "per_it_us": per_it, "F": F}


def _split_per_call(X, mu, G, nu, m, ftol=0.0):
    """``(fixed, per_iteration)`` µs of a call: the calls replayed once more, each timed on its
    own from Python (about 1 µs of dispatch each), the least-squares line of time against TANG
    iterations over the calls below the 95th percentile of time (host stalls dropped)."""
    nc, n, _ = X.shape
    ws = [(np.zeros((m, m)), np.zeros((m, m)), np.zeros((m, m)))
          + _xk.new_workspace(m, m, _xk.TOTALS_MEMORY) for _ in range(nc)]
    f = _xk.exact_totals_ws
    T, I = [], []
    for t in range(n):
        for c in range(nc):
            x = X[c, t]
            if not x[2] > 0.0:      # unloaded: the callback does not call the solver
                continue
            t0 = time.perf_counter_ns()
            f(x[0], x[1], x[2], x[3], x[4], x[5], mu, G, nu, m, m, *ws[c], ftol)
            T.append(time.perf_counter_ns() - t0)
            I.append(ws[c][6][8])
    T = np.array(T) * 1e-3
    keep = T <= np.percentile(T, 95)
    A = np.vstack([np.ones(int(keep.sum())), np.array(I, dtype=float)[keep]]).T
    c0, c1 = np.linalg.lstsq(A, T[keep], rcond=None)[0]
    return float(c0), float(c1)


#: the study scenes replayed beside the cone: study_0.40's profiles' contact moves between two
#: zones, study_0.18's keeps two points in contact on every wheel
STUDY = (SCN.parent / "study_0.40.toml", SCN.parent / "study_0.18.toml")
#: the replay's second stopping test: the time loop's default force-step test (mu fn)
EXACT_FTOL = coupling.EXACT_FTOL_DEFAULT


def _sci(x: float) -> str:
    """``x`` as the docs write it: 1e-4, not 0.0001."""
    m, e = f"{x:.0e}".split("e")
    return f"{m}e{int(e)}"


def _window(r: dict) -> str:
    """A replay row's simulated time: its length from the start, or its interval."""
    t0 = r.get("t0", 0.0)
    return f"{r['sim_s']:g} s" if t0 == 0.0 else f"{t0:g}-{t0 + r['sim_s']:g} s"


def replay_table(dt: float = 1e-3, grids=((20, 0.6), (40, 0.3)), study_s: float = 0.45,
                 cycle=(8.0, 0.45)) -> list[str]:
    """The exact solver's calls of an RK4 run, recorded and replayed without MuJoCo: time per
    call and TANG iterations by Runge-Kutta stage (the stages are what the solver's predictor
    in ``wheelrail.exact._tangential_kernels.tang_steady_ws`` has to follow), per (grid, simulated
    s) on the cone scene at ``dt``, on study_0.40 and study_0.18 at their own step for their
    first ``study_s``, and on study_0.40's limit cycle (``cycle``: start, length in s), each at
    the max-step test and at the default force-step test (with its largest force difference
    from the max-step solves)."""
    rows = [r for g, sim_s in grids for r in _replay_row(sim_s, dt, g, ftols=(0.0, EXACT_FTOL))]
    for path in STUDY:
        rows += _replay_row(study_s, None, 20, path, ftols=(0.0, EXACT_FTOL))
    rows += _replay_row(cycle[1], None, 20, STUDY[0], ftols=(0.0, EXACT_FTOL), t0=cycle[0])
    out = ["\n### Exact solver calls of an RK4 run, replayed\n",
           f"The callback's exact-solver calls of the run above (RK4 {1e3 * dt:g} ms, cone 0.4, "
           f"{rows[0]['contacts']} loaded contacts; the run's first simulated seconds as in the "
           "table) and of study_0.40 and study_0.18 at their shipped step (study_0.40's worn "
           "profile's contact moves between two zones on the tread as the wheelset runs across; "
           "study_0.18 keeps two points in contact on every wheel), from the start of each run and, "
           f"for study_0.40, in its limit cycle ({cycle[0]:g}-{cycle[0] + cycle[1]:g} s), recorded "
           "and solved again in call order through `exact_totals_ws` (one workspace per contact, "
           "as in the callback, which skips an unloaded contact and keeps its workspace; from "
           "empty workspaces; no MuJoCo): the cost of the solver alone, on the run's own grid. "
           f"\"Load changing\": calls whose contact's normal load differs from its last call's by "
           f"more than {100 * LOAD_STEP:g} % (or that start a contact).\n",
           "\"Per call\": each call timed on its own (from Python), the least-squares line of "
           "its time against its TANG iterations (the calls below the 95th percentile of time). "
           "\"Force difference\": the largest |F| difference of a call from the same call solved "
           "at the max-step test, in μ·fn of the call.\n",
           "| scene | RK4 step (ms) | grid | stopping test | calls (simulated s) | time per call (median of 3) | "
           "per call: fixed + per TANG iteration | "
           "TANG iterations per call | by RK stage 1 / 2 / 3 / 4 | load changing: share of calls, "
           "iterations | other calls: iterations | force difference |",
           "|---|---:|---|---|---:|---:|---|---:|---|---|---:|---:|"]
    for r in rows:
        test = f"force step {_sci(r['ftol'])} (default)" if r["ftol"] > 0 else "max step 1e-6"
        out.append(f"| {r['scene']} | {1e3 * r['dt']:g} | {r['grid']}x{r['grid']} | {test} | {r['calls']} ({_window(r)}) | "
                   f"{r['us']:.0f} µs | {r['fixed_us']:.0f} + {r['per_it_us']:.0f} µs | {r['its']:.2f} | "
                   + " / ".join(f"{v:.2f}" for v in r["stage"])
                   + f" | {100 * r['moving']:.0f} %, {r['its_moving']:.1f} | {r['its_steady']:.2f} | "
                   + (f"{r['ferr']:.1e} |" if r["ftol"] > 0 else "- |"))
    return out


def run() -> str:
    methods = ["linear", "fastsim", "fastsim-elliptic", "exact"]
    rows = []
    for integ, dt in SETUPS:
        for meth in methods:
            if meth == "exact" and integ == "RK4" and dt < 5e-4:
                continue
            try:
                rows.append(measure(meth, integ, dt))
                if meth == "exact" and integ == "RK4" and dt == 1e-3:
                    rows.append(measure(meth, integ, dt, exact_warm=False))
            except Exception as e:  # pragma: no cover - report, don't hide
                rows.append({"method": meth, "integrator": integ, "dt": dt, "error": str(e)})
        if integ == "RK4" and dt <= LINKS_MAX_DT:   # the physical-link build beside it, side by side
            rows.append(measure("fastsim", integ, dt, suspension="links"))
    # warm-started exact rows: split against the FASTSIM row of the same set-up (module doc)
    fsr = {(r["integrator"], r["dt"]): r for r in rows
           if r.get("method") == "fastsim" and "error" not in r}
    for r in rows:
        f = fsr.get((r.get("integrator"), r.get("dt")))
        if r.get("method") == "exact" and "error" not in r and f is not None:
            r["mujoco"] = f["mujoco"]
            r["creep"] = max(r["wall_per_sim_s"] - f["mujoco"] - r["geometry"] - r["suspension"], 0.0)
            r["dagger"] = True
    out = ["## Vehicle simulation (`sim`)\n",
           "Two-axle vehicle, element build (20 DOF, 24 friction states; the physical-link build, "
           "40 DOF and 8 link loops, beside it), four tread contacts, cone 0.4 at 90 km/h, "
           "FASTSIM grid 20x20, one core. Seconds of wall time per simulated second; the split "
           "is explained in `bench/bench_sim.py`.\n",
           "| method | integrator | dt (ms) | wall / sim s | MuJoCo step | suspension elements | geometry + Hertz | creep forces | x real time | growth rate vs RK4 0.25 ms |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    ref = {r["method"]: r.get("growth_rate_per_s") for r in rows
           if r.get("integrator") == "RK4" and r.get("dt") == 2.5e-4}
    for r in rows:
        if "error" in r:
            out.append(f"| {r['method']} | {r['integrator']} | {1e3 * r['dt']:g} | failed: {r['error']} | | | | | | |")
            continue
        if not r["finite"]:
            out.append(f"| {r['method']} | {r['integrator']} | {1e3 * r['dt']:g} | unstable (MuJoCo bad qacc) | | | | | | |")
            continue
        g, g0 = r.get("growth_rate_per_s"), ref.get(r["method"])
        # a run that derailed or diverged is no speed figure: say so next to its wall time
        acc = (f"{100 * (g / g0 - 1):+.1f} %" if g is not None and g0
               else "n/a" if r.get("status", "ok") == "ok" else f"n/a: the 1.5 s run {r['status']}")
        out.append(f"| {r['method']} | {r['integrator']} | {1e3 * r['dt']:g} | {r['wall_per_sim_s']:.3f} s | "
                   f"{r['mujoco']:.3f} s{' †' if r.get('dagger') else ''} | {r['suspension']:.3f} s | "
                   f"{r['geometry']:.3f} s | "
                   f"{r['creep']:.3f} s{' †' if r.get('dagger') else ''} | "
                   f"{r['realtime_factor']:.1f} | {acc} |")
    ex = {r["method"]: r for r in rows if r.get("integrator") == "RK4" and r.get("dt") == 1e-3
          and str(r.get("method")).startswith("exact") and "error" not in r}
    if "exact" in ex and "exact (cold start)" in ex:
        out.append(f"\nExact solver in the loop, RK4 1 ms, 20x20: warm start "
                   f"{ex['exact (cold start)']['wall_per_sim_s'] / ex['exact']['wall_per_sim_s']:.1f}x "
                   "faster than solving every call from zero (same run, side by side). The exact "
                   "rows stop at TANG's max-step test alone (`exact_ftol` 0; the scenes' default "
                   "force-step test: section `scenes`). † split against the FASTSIM row's MuJoCo "
                   "step (module doc).")
    fs = [r for r in rows if r.get("method") == "fastsim" and "error" not in r and r["finite"]
          and r.get("integrator") == "RK4" and r.get("build") == "elements"]
    best = max(fs, key=lambda r: r["realtime_factor"]) if fs else None
    if best:
        shipped = scenario.load(SCN).options.timestep
        out.append(f"\nFASTSIM 20x20, element build, RK4: fastest {best['realtime_factor']:.1f}x real time "
                   f"(dt = {1e3 * best['dt']:g} ms; the scene ships with {1e3 * shipped:g} ms, its "
                   "convergence: tests/sim/test_shipped_step.py). The last column is the growth rate of a 1.5 s run "
                   "against RK4 0.25 ms, a growth-phase fit that the step moves more than the 10 s "
                   "runs' rate: the Euler set-ups are first-order and visibly off (docs/validation/"
                   "vehicle.md, numerics).")
    lost = [r for r in rows if r.get("build") == "links" and r.get("status", "ok") != "ok"]
    if lost:
        out.append("The physical-link rows time the stepping only: their 1.5 s run leaves the cone's "
                   "contact table, because MuJoCo's `frictionloss` on the link hinges has no "
                   "stiffness (a damper below its limit, not a stick), so nothing holds the hangers "
                   "and the vehicle hunts as without friction, while the element build's friction "
                   "states stick and the same release decays (docs/validation/vehicle.md, "
                   "sensitivity).")
    out += replay_table()
    out += options_table()
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(run())
