"""The shipped study scenes at the step they ship with: speed as a user gets it, and its floor.

Each scene of ``sim/scenarios/study_*.toml`` is run as ``python -m sim run`` runs it
(``sim.runner.run``: logging every 5 ms, body poses recorded, health checks; one core),
``N_RUNS`` times, the median of its summaries' ``realtime_factor`` (simulated s / wall s); the
same model stepped on without logging (``mj_step(nstep=...)``) for the bare integration, the
median of as many. The runs go round the scenes in turn (the shared host stalls for seconds:
in turn, a stall takes one run of several scenes, not every run of one). The split per simulated
second, at the bare run's final state, timing the compiled kernels in a loop (as bench_sim):
"geometry" = the wheel-rail kernel with method "none" (contact points, penetration, Hertz, the
hidden-point search), "creep forces" = the kernel with the scene's method minus "geometry",
"suspension" = the force elements, each times the evaluations per simulated second (4 per RK4
step); "MuJoCo" = bare stepping minus the three. The floor is what the contact evaluations
alone (geometry + creep forces) cost: the fastest the scene could run if MuJoCo, the suspension
and logging cost nothing. The third column from the end runs each scene as run with method
"exact-table" instead; the last two the exact solver itself (each scene's whole run, one run each,
at its default stopping test, TANG's force-step test at 1e-4, and with the max-step test alone,
``exact_ftol`` 0).
"""
from __future__ import annotations

import pathlib
import statistics
import time

import mujoco
import numpy as np
from numba import njit

from sim import coupling, runner, scenario, series
from sim import suspension as _susp

from .bench_sim import _sci

SC = pathlib.Path(__file__).resolve().parents[1] / "sim" / "scenarios"
SIM_S = 10.0


@njit   # not cached: it closes over the coupling's kernel
def _loop(qpos, qvel, qfrc, ud, n):
    s = 0
    for _ in range(n):
        s += coupling.kernel(qpos, qvel, qfrc, ud, False)
    return s


@njit
def _susp_loop(qpos, qvel, qfrc, act, ud, off, n):
    for _ in range(n):
        _susp.kernel(qpos, qvel, qfrc, act, ud, off)
    return qfrc[0]


def _best(f, n: int) -> float:
    f(10)
    ts = []
    for _ in range(5):
        t0 = time.perf_counter()
        f(n)
        ts.append((time.perf_counter() - t0) / n)
    return min(ts)


def _split(d, n: int = 4000) -> tuple[float, float, float]:
    """Seconds per evaluation: geometry, creep forces, suspension elements."""
    q = np.zeros(d.qvel.shape[0])
    full = d.userdata.copy()
    none = d.userdata.copy()
    none[coupling.H_METHOD] = coupling.METHODS["none"]
    t_full = _best(lambda k: _loop(d.qpos, d.qvel, q, full, k), n)
    t_geo = _best(lambda k: _loop(d.qpos, d.qvel, q, none, k), n)
    off = int(d.userdata[coupling.H_OFF_SUSP])
    t_susp = 0.0
    if off > 0:
        ud, act = d.userdata.copy(), d.act.copy()
        t_susp = _best(lambda k: _susp_loop(d.qpos, d.qvel, q, act, ud, off, k), n)
    return t_geo, max(t_full - t_geo, 0.0), t_susp


#: runs of each scene as run (and of its bare stepping, and of exact-table); the table gives the
#: medians. The runs go round the scenes in turn, so that a stall of the shared host (seconds at
#: a time) takes one run of several scenes rather than every run of one.
N_RUNS = 5
#: the exact solver's runs: the whole run, as the scene's summary.json reports it (one run of each,
#: scene after scene: a run takes 4-60 s), at the scene's own stopping test (None: its
#: exact_ftol left as the scene file sets it; the shipped scenes leave it unset, so 1e-4) and at
#: the max-step test alone (0)
EXACT_S = SIM_S
EXACT_FTOLS = (None, 0.0)


def _bare(name: str) -> tuple[float, object]:
    """Wall s per simulated s of the scene's integration alone (no logging), and its data."""
    scn = scenario.load(SC / f"{name}.toml").replace(duration_s=SIM_S).validate()
    sim = runner.prepare(scn)
    m, d = sim.model, sim.data
    nstep = int(round(SIM_S / m.opt.timestep))
    with coupling.installed():
        mujoco.mj_step(m, d, nstep=nstep // 10)             # run-in, outside the timing
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=nstep)
        return (time.perf_counter() - t0) / SIM_S, sim


def scene_rows(names: list[str]) -> list[dict]:
    """Per scene: the runs as run and the bare stepping (each N_RUNS times, round the scenes in
    turn), the split of the last bare run's final state."""
    scns = {n: scenario.load(SC / f"{n}.toml").replace(duration_s=SIM_S).validate() for n in names}
    rts = {n: [] for n in names}
    bares = {n: [] for n in names}
    last = {}
    for _ in range(N_RUNS):
        for n in names:
            rts[n].append(runner.run(scns[n], None, record=True)[0]["realtime_factor"])
        for n in names:
            b, last[n] = _bare(n)
            bares[n].append(b)
    rows = []
    for n in names:
        sim = last[n]
        m, d = sim.model, sim.data
        bare = statistics.median(bares[n])
        t_geo, t_creep, t_susp = _split(d)
        evals = (4 if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 else 1) / m.opt.timestep
        geo, creep, susp = t_geo * evals, t_creep * evals, t_susp * evals
        rows.append({"scene": n, "dt_ms": 1e3 * m.opt.timestep, "rt_run": statistics.median(rts[n]),
                     "rt_runs": rts[n], "rt_bare": 1.0 / bare,
                     "mujoco": max(bare - geo - creep - susp, 0.0), "geometry": geo,
                     "creep": creep, "suspension": susp, "rt_floor": 1.0 / (geo + creep),
                     "contacts": int(np.sum(np.nan_to_num(coupling.outputs(d.userdata)[:2, :, :, coupling.O_FN]) > 0)
                                     + np.sum(np.nan_to_num(coupling.hidden_outputs(d.userdata)[:2, :, coupling.O_FN]) > 0))})
    return rows


def method_rt(name: str, method: str, sim_s: float, n: int = 1, **kw) -> float:
    """x real time of ``name`` run with ``method`` for ``sim_s`` simulated seconds (median of
    ``n`` runs); ``kw``: further scenario fields (e.g. ``exact_ftol``)."""
    scn = scenario.load(SC / f"{name}.toml").replace(method=method, duration_s=sim_s, **kw).validate()
    return statistics.median(runner.run(scn, None, record=True)[0]["realtime_factor"] for _ in range(n))


def run() -> str:
    series.warm_up()
    names = sorted(p.stem for p in SC.glob("study_*.toml"))
    scene_rows(names[:1])                                   # JIT and caches, outside the timing
    method_rt(names[0], "exact-table", 0.05)
    method_rt(names[0], "exact", 0.01)
    rows = scene_rows(names)
    tables = {r["scene"]: [] for r in rows}
    for _ in range(N_RUNS):
        for r in rows:
            tables[r["scene"]].append(method_rt(r["scene"], "exact-table", SIM_S))
    for r in rows:
        r["rt_table"] = statistics.median(tables[r["scene"]])
    # the exact solver, each scene's whole run, at its default stopping test (TANG's force-step
    # test at 1e-4) and with the max-step test alone (exact_ftol 0)
    for r in rows:
        r["rt_exact"] = [method_rt(r["scene"], "exact", EXACT_S,
                                   **({} if ftol is None else {"exact_ftol": ftol}))
                         for ftol in EXACT_FTOLS]
    out = ["## The study scenes at their shipped step (`sim/scenarios/study_*.toml`)", "",
           f"Each scene's {SIM_S:g} s run as `python -m sim run` runs it (logging, health checks; "
           f"FASTSIM 20x20, one core; the median of {N_RUNS} runs, whose range the line below the "
           "table gives), then its integration alone (the median of as many) and the split per "
           "simulated second (bench/bench_scenes.py explains each column); the runs go round the "
           "scenes in turn. The floor: the contact evaluations alone.",
           "",
           "| scene | dt (ms) | loaded contacts at the end | x real time, as run | x real time, bare stepping | "
           "MuJoCo (s / sim s) | suspension | geometry | creep forces | floor: contacts alone, x real time | "
           "x real time as run, exact-table | x real time as run, exact | exact, exact_ftol 0 |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r['scene']} | {r['dt_ms']:g} | {r['contacts']} | {r['rt_run']:.1f} | {r['rt_bare']:.1f} | "
                   f"{r['mujoco']:.3f} | {r['suspension']:.3f} | {r['geometry']:.3f} | {r['creep']:.3f} | "
                   f"{r['rt_floor']:.1f} | {r['rt_table']:.1f} | {r['rt_exact'][0]:.2f} | {r['rt_exact'][1]:.2f} |")
    worst = min(rows, key=lambda r: r["rt_run"])
    lo = min(min(r["rt_runs"]) for r in rows)
    hi = max(max(r["rt_runs"]) for r in rows)
    out += ["", f"FASTSIM 20x20: slowest as run {worst['scene']} at {worst['rt_run']:.1f}x real time "
            f"(its {N_RUNS} runs {', '.join(f'{x:.1f}' for x in worst['rt_runs'])}; aim 20x; single "
            f"runs of all scenes {lo:.1f}-{hi:.1f}x); median over the scenes {statistics.median(r['rt_run'] for r in rows):.1f}x. "
            f"The tabulated exact theory: median {statistics.median(r['rt_table'] for r in rows):.1f}x. "
            f"The exact solver in the loop (20x20, warm-started, TANG's force-step test at "
            f"{_sci(coupling.EXACT_FTOL_DEFAULT)} mu fn, the default; each scene's {EXACT_S:g} s run, "
            f"one run of each, in turn): "
            f"{min(r['rt_exact'][0] for r in rows):.2f}-{max(r['rt_exact'][0] for r in rows):.2f}x; "
            f"with the max-step test alone (`exact_ftol = 0`): "
            f"{min(r['rt_exact'][1] for r in rows):.2f}-{max(r['rt_exact'][1] for r in rows):.2f}x."]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(run())
