"""Sweep throughput: a plain loop, Dask with 1 and 2 workers, and ``mujoco.rollout``.

Six points of the study vehicle (two-axle, FASTSIM 20x20, cone scenes of six conicities,
RK4 at 1 ms, 2 s simulated each) are run by every engine from this one process, three times
(the in-process engines in interleaved rounds, then each Dask cluster's; medians reported):

- a plain loop calling ``sim.runner.run`` (the baseline), with and without recording the
  bodies' poses (``record``; the contact outputs and status checks are logged either way);
- ``sim.sweep.execute`` on a local Dask cluster of 1 and of 2 single-threaded worker
  processes, the sweep's own point function and one with ``record=False`` (cluster start-up
  timed separately, since an existing cluster does not pay it);
- ``mujoco.rollout`` over the same points, each point with its own model and ``MjData``
  (the speed, the contact table and the callback's working state live in ``d.userdata``, which
  rollout's initial state, ``mjSTATE_FULLPHYSICS``, neither sets nor resets), on 1 thread
  (one call per point) and on 2 (a pool of two Python threads, each calling rollout on one
  point; rollout releases the GIL). Rollout returns states only: the wheelsets' lateral
  histories are taken from them and their growth rates computed, nothing else.

Before timing, every rollout trajectory is compared with ``sim.runner.simulate``'s series at
the log times (wheelset lateral positions and yaws, carbody) and the final ``qpos``.

Each engine's CPU time is measured too (this process's, plus the Dask workers' own): the
runs per CPU-minute do not depend on how many cores other processes leave free, the runs per
minute of wall time do.
"""
from __future__ import annotations

import json
import os
import pathlib
import statistics
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
BASE = REPO / "sim" / "scenarios" / "study_cone_0.18.toml"
CONICITIES = [0.05, 0.1, 0.18, 0.25, 0.3, 0.4]
DURATION_S = 2.0
DT_S = 1e-3
ROUNDS = 3


def _sweep_file(tmp: pathlib.Path, name: str) -> pathlib.Path:
    p = tmp / f"{name}.toml"
    p.write_text(f"""
[sweep]
name = "bench"
base = "{BASE}"
task = "run"
out = "{tmp / name}"
[grid]
conicity = {CONICITIES}
duration_s = [{DURATION_S}]
timestep = [{DT_S}]
""")
    return p


def _warm():
    from sim import runner, scenario

    sc = scenario.load(BASE)
    runner.run(sc.replace(duration_s=0.05, timestep=DT_S).validate(), None)
    return True


def _run_point_unrecorded(base: str, task: str, overrides: tuple, run_dir: str) -> dict:
    """``sim.sweep.run_point`` for task "run" with ``record=False`` (same summary file)."""
    from sim import runner, scenario

    sc = scenario.load(base).replace(**dict(overrides)).validate()
    summary, _ = runner.run(sc, None, record=False)
    run_dir = pathlib.Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "summary.json").write_text(json.dumps(runner._jsonable(summary)))
    return summary


def _points():
    from sim import scenario

    base = scenario.load(BASE).replace(duration_s=DURATION_S, timestep=DT_S)
    return [base.replace(conicity=c).validate() for c in CONICITIES]


def _loop(scns, record: bool):
    from sim import runner

    return [runner.run(s, None, record=record)[0]["growth_rate_per_s"] for s in scns]


def _rollout_prepare(scn):
    """(sim, initial state, steps, log stride) of one point for ``mujoco.rollout``."""
    import mujoco

    from sim import runner

    sim = runner.prepare(scn)
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.empty(mujoco.mj_stateSize(sim.model, full))
    mujoco.mj_getState(sim.model, sim.data, s0, full)
    dt = sim.model.opt.timestep
    every = max(1, int(round(scn.log_dt_s / dt)))
    nlog = int(scn.duration_s / (every * dt)) + 1
    return sim, s0, (nlog - 1) * every, every


def _rollout_one(scn):
    """Roll one point out; returns its log-time qpos (nlog x nq) and its growth rate."""
    import mujoco.rollout

    from sim import analysis

    sim, s0, nstep, every = _rollout_prepare(scn)
    m = sim.model
    states, _ = mujoco.rollout.rollout(m, sim.data, s0, nstep=nstep,
                                       initial_warmstart=sim.data.qacc_warmstart[None])
    logged = np.vstack([s0[None], states[0, every - 1::every]])     # time, qpos, qvel, ...
    q, t = logged[:, 1:1 + m.nq], logged[:, 0] - s0[0]
    nws = sim.info.n_wheelsets
    rate = max(analysis.oscillation(t, q[:, sim.ws_qadr[w] + 1], scn.speed)["growth_rate_per_s"]
               for w in range(nws))
    return q, rate


def _rollout(scns, nthread: int):
    if nthread == 1:
        return [_rollout_one(s)[1] for s in scns]
    with ThreadPoolExecutor(nthread) as ex:
        return [r for _, r in ex.map(_rollout_one, scns)]


def _yaw(q):
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _check_rollout(scns) -> float:
    """Largest difference between rollout's trajectories and sim.runner.simulate's (wheelset y
    and yaw, carbody y and yaw at every log time, final qpos), each point run alone and two at a
    time on two threads."""
    from sim import runner

    worst = 0.0
    refs = []
    for s in scns:
        sim = runner.prepare(s)
        ser, status, _ = runner.simulate(sim, s.duration_s, record=False)
        assert status == "ok", status
        refs.append((sim, ser))
    with ThreadPoolExecutor(2) as ex:
        threaded = list(ex.map(_rollout_one, scns))
    for (sim, ser), s, (q2, _) in zip(refs, scns, threaded):
        for q, _r in (_rollout_one(s), (q2, None)):
            nws = sim.info.n_wheelsets
            y = np.stack([q[:, sim.ws_qadr[w] + 1] for w in range(nws)], 1)
            yaw = np.stack([_yaw(q[:, sim.ws_qadr[w] + 3:sim.ws_qadr[w] + 7]) for w in range(nws)], 1)
            diffs = [y - ser["wheelset_y"][:, :nws], yaw - ser["wheelset_yaw"][:, :nws],
                     q[-1] - sim.data.qpos]
            if sim.car_qadr is not None:
                diffs += [q[:, sim.car_qadr + 1] - ser["carbody_y"],
                          _yaw(q[:, sim.car_qadr + 3:sim.car_qadr + 7]) - ser["carbody_yaw"]]
            assert q.shape[0] == len(ser["t"])
            worst = max(worst, max(float(np.max(np.abs(d))) for d in diffs))
    return worst


def _check_native_pool(duration_s: float = 0.5) -> tuple[float, float]:
    """One rollout call over four points with two MjData as its thread pool (rollout's own
    threading): its datas belong to the pool's threads, not to the points. Largest qpos
    difference from each point run alone, for points that differ in their initial offset only
    (their userdata are identical) and for points that differ in speed (they are not)."""
    import mujoco
    import mujoco.rollout

    from sim import runner, scenario

    base = scenario.load(BASE).replace(duration_s=duration_s, timestep=DT_S)
    worst = []
    for field, values in (("y0_m", [0.001, 0.002, 0.003, 0.004]),
                          ("speed_kmh", [60.0, 90.0, 120.0, 150.0])):
        scns = [base.replace(**{field: v}).validate() for v in values]
        alone = [_rollout_one(s)[0][-1] for s in scns]
        prep = [_rollout_prepare(s) for s in scns]
        m, nstep = prep[0][0].model, prep[0][2]
        pool = [prep[0][0].data, prep[1][0].data]
        states, _ = mujoco.rollout.rollout(m, pool, np.stack([p[1] for p in prep]), nstep=nstep)
        worst.append(max(float(np.max(np.abs(states[k, -1, 1:1 + m.nq] - alone[k])))
                         for k in range(len(scns))))
    return worst[0], worst[1]


def _timed(fn, cpu_extra=lambda: 0.0):
    c0, x0, t0 = time.process_time(), cpu_extra(), time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0 + cpu_extra() - x0, out


def _dask_rows(tmp, rounds: int):
    from distributed import Client, LocalCluster

    from sim import sweep

    rows = {}
    for nw in (1, 2):
        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=nw, threads_per_worker=1, processes=True,
                               dashboard_address=None, host="127.0.0.1")
        client = Client(cluster)
        client.wait_for_workers(nw)
        client.run(_warm)               # imports + numba caches on every worker, not timed
        t_start = time.perf_counter() - t0
        addr = cluster.scheduler_address

        def workers_cpu():
            return sum(client.run(time.process_time).values())

        for label, fn in (("", sweep.run_point), (", record=False", _run_point_unrecorded)):
            key = f"Dask local cluster, {nw} worker{'s' if nw > 1 else ''}{label}"
            res = []
            for r in range(rounds):
                s = sweep.load(_sweep_file(tmp, f"dask{nw}{'u' if label else ''}{r}"))
                wall, cpu, _ = _timed(lambda: sweep.execute(s, scheduler=addr, run_fn=fn),
                                      workers_cpu)
                res.append((wall, cpu))
            rows[key] = (nw, res, t_start)
        client.close()
        cluster.close()
    return rows


def run() -> str:
    from sim import coupling, runner, series

    scns = _points()
    n = len(scns)
    tmp = pathlib.Path(tempfile.mkdtemp())
    load0 = os.getloadavg()[0]
    # warm-up (JIT caches loaded) outside the timing
    runner.run(scns[0].replace(duration_s=0.05).validate(), None)
    series.warm_up()
    with coupling.installed():
        worst = _check_rollout(scns)
        pool_same, pool_speed = _check_native_pool()
    engines = [("plain loop (in process)", 1, lambda: _loop(scns, True)),
               ("plain loop (in process), record=False", 1, lambda: _loop(scns, False)),
               ("mujoco.rollout, 1 thread (states only)", 1, lambda: _rollout(scns, 1)),
               ("mujoco.rollout, 2 threads (states only)", 2, lambda: _rollout(scns, 2))]
    res = {name: [] for name, _, _ in engines}
    rates = {}
    for _ in range(ROUNDS):
        for name, nc, fn in engines:
            if "rollout" in name:
                with coupling.installed():
                    wall, cpu, out = _timed(fn)
            else:
                wall, cpu, out = _timed(fn)
            res[name].append((wall, cpu))
            rates[name] = out
    for name in (engines[2][0], engines[3][0]):     # rollout's growth rates are the loop's
        assert np.array_equal(rates[engines[0][0]], rates[name], equal_nan=True), rates
    rows = [(name, nc, res[name], 0.0) for name, nc, _ in engines]
    for key, (nw, r, ts) in _dask_rows(tmp, ROUNDS).items():
        rows.append((key, nw, r, ts))
    load1 = os.getloadavg()[0]
    med = {name: (statistics.median(w for w, _ in r), statistics.median(c for _, c in r))
           for name, _, r, _ in rows}
    t_loop = med[rows[0][0]][0]
    out = ["## Sweep throughput\n",
           f"{n} runs of the two-axle study vehicle (FASTSIM 20×20, cone scenes of conicity "
           f"{', '.join(f'{c:g}' for c in CONICITIES)}, RK4 {DT_S * 1e3:g} ms, "
           f"{DURATION_S:g} s simulated each), every engine on the same points, median of "
           f"{ROUNDS} rounds (the in-process engines' interleaved). Each engine's time includes building every point's "
           "model and contact table. Cluster start-up (with each worker's imports and "
           "numba-cache loading) is timed apart: an existing, warm cluster does not pay it. "
           "CPU is this process's plus the Dask workers'; runs per CPU-minute do not depend on "
           "how many cores other processes leave free, runs per minute per core (wall time × "
           f"cores used) do: load average {load0:.1f} before, {load1:.1f} after, on "
           f"{os.cpu_count()} cores.\n",
           "| engine | cores | wall (s) | CPU (s) | runs per minute | runs per minute per core "
           "| runs per CPU-minute | speed-up vs loop | start-up (s) |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, nc, _, ts in rows:
        w, c = med[name]
        out.append(f"| {name} | {nc} | {w:.2f} | {c:.2f} | {n / w * 60:.0f} | "
                   f"{n / w * 60 / nc:.0f} | {n / c * 60:.0f} | {t_loop / w:.2f} | {ts:.1f} |")
    out.append(f"\nRollout against `sim.runner.simulate` (each point alone and two at a time on "
               f"two threads; wheelset and carbody lateral positions and yaws at every log time, "
               f"final qpos): largest difference {worst:.1e} (m or rad); the growth rates are "
               "identical.")
    out.append(f"One rollout call over several points with several MjData (rollout's own thread "
               f"pool) gives each pool thread a data, not each point: over points differing in "
               f"their initial offset only (identical userdata) it matches the points run alone "
               f"(largest qpos difference {pool_same:.1e}); over points differing in speed a "
               f"point runs with another point's speed and contact data (difference "
               f"{pool_speed:.2g} after 0.5 s).")
    out += ["", *_reading(rows, med, n)]
    return "\n".join(out) + "\n"


def _reading(rows, med, n: int) -> list[str]:
    """What the table says: rollout's and Dask's cost per run against the loop's, whether the
    second core showed, and which engine serves what."""
    names = [r[0] for r in rows]
    loop, ro1, ro2, d1, d2 = (med[names[i]] for i in (0, 2, 3, 4, 6))
    par_threads, par_workers = ro1[0] / ro2[0], d1[0] / d2[0]
    lines = [f"Per CPU-second, rollout runs {loop[1] / ro1[1]:.2f}× as many points as the plain "
             "loop: the loop's logging and checks (compiled with the steps, sim.stepping) and "
             "its summary are all it saves; stepping (MuJoCo and the callback) is the rest. Dask "
             f"costs {(d1[1] - loop[1]) / n:.2f} CPU-s and {(d1[0] - loop[0]) / n:.2f} s of wall "
             f"time per run more than the loop on 1 worker, i.e. {(d1[1] / loop[1] - 1) * 100:.0f} % "
             "at runs this short (the worker loads and validates the scenario and writes the "
             "summary, the scheduler round trip, the sweep table); its cost per task is fixed, so "
             "it shrinks in proportion as runs get longer."]
    if max(par_threads, par_workers) < 1.3:
        lines.append(f"\nIn this measurement the second core was not free (other processes kept "
                     f"both busy): 2 threads ran {par_threads:.2f}× and 2 Dask workers "
                     f"{par_workers:.2f}× as fast as 1, so the 2-core rows' wall times do not show "
                     "what a free second core gives; the CPU columns compare the engines.")
    lines.append(
        "\nWhat rollout does not give: it returns states only (time, qpos, qvel, act at every "
        "step): none of the runner's per-sample checks (a non-finite state, a velocity beyond "
        "bounds, a normal-force explosion, lift-off and its derailed/diverged verdict), no "
        "contact outputs (patches, creepages, forces), no summary or run folder. A MuJoCo warning "
        "(e.g. a bad acceleration) ends a trajectory and repeats its last state to the end; the "
        "callback's sticky counts in each point's userdata (a wheelset outside its table, "
        "failed creep-force evaluations) can be read after the call.")
    lines.append(
        "\nWhich engine for what: `sim.sweep` on Dask for sweeps whose points need their "
        "status, summary and outputs, that must resume after an interruption or use other "
        "machines, and for long runs, where its cost per task is small. `mujoco.rollout` with one "
        "model and MjData per point (`sim.runner.prepare`), one call per point on a pool of "
        "threads in one process, for many short runs whose states suffice (a growth rate or "
        "amplitude from the wheelsets' lateral histories: critical-speed bisections, "
        "bifurcation ramps, growth-rate maps): the same trajectories bit for bit, no worker "
        "start-up, the cheapest per CPU-second; the checks are then the caller's. Rollout's own "
        "thread pool (one call, several MjData) only for points whose userdata are identical, "
        "i.e. that differ in their initial state alone.")
    return lines


if __name__ == "__main__":
    print(run())
