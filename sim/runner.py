"""Run a scenario: build the scene's model, install the coupling, integrate, log, summarise.

The vehicle is simulated in a frame moving with the nominal speed ``V`` along the straight
track (a Galilean frame: no fictitious forces). The coupling adds ``V`` to the wheelsets'
forward velocity when it forms the creepages; logged positions add ``V t`` back, so
``body_pos`` is in the track frame (docs/run_folder.md).

Statuses: ``"ok"``; ``"derailed"`` when a wheelset leaves its contact table (the lateral
range where the geometry knows a contact: beyond it the flange climbs or the wheel drops)
or lifts off both rails; ``"diverged"`` when the state turns non-finite, MuJoCo reports a bad
acceleration, a velocity exceeds physical bounds, a normal force exceeds 10x the static wheel
load, a wheelset is off both rails for 50 ms after a lift that began with its lateral
displacement within the flange clearance (it cannot have climbed: a numerical blow-up, its reason
starts with ``"numerical: try a smaller dt"``; lifted beyond the clearance it is "derailed") or
leaves its table straight from such a lift (thrown off without climbing a flange), or the creep-force
method fails (the exact
solver did not converge: :func:`sim.coupling.failure`; with method "exact" the run is stepped
one time step at a time so it stops right after the failing step); ``"interrupted"`` when the
user stops it (Ctrl-C, KeyboardInterrupt). A run that stops early keeps everything logged until
then and says why. Every output file is written under a temporary name and renamed when
complete, so a file under its final name is never partial.

The steps and the logged samples between status checks run in compiled code
(:func:`sim.stepping.advance`, ``mj_step`` called through MuJoCo's library), which hands a
sample back to the checks here as soon as anything is flagged; where that is not available
(another MuJoCo version, its library not found, another passive callback installed) the same
loop runs in Python, sample by sample.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import pathlib
import sys
import time

import mujoco
import numpy as np

from models.two_axle import builder
from . import analysis, coupling, own_profiles, series, stepping
from .scenario import Scenario

CONTACT_FIELDS = series.CONTACT_FIELDS
HIDDEN_FIELDS = series.HIDDEN_FIELDS


@dataclasses.dataclass
class Sim:
    scenario: Scenario
    model: mujoco.MjModel
    data: mujoco.MjData
    info: builder.Info
    table: object
    ws_qadr: list
    ws_dadr: list
    car_qadr: int | None
    car_dadr: int | None


def prepare(scn: Scenario, *, y0: float | None = None, speed: float | None = None) -> Sim:
    """Model, data and initial state of a scenario (callback not yet installed)."""
    tab = scn.table()
    gtab = scn.gap_table(tab)
    # no visual geoms: the runs log their own shapes, and MuJoCo need not place the geoms
    model, info = builder.build(scn.vehicle_params(), options=scn.options, nuserdata=coupling.userdata_size(
        tab.n, gtab, method=scn.method, grid=scn.grid, nu=scn.vehicle_params()["contact"]["nu"]),
        visual=False)
    data = mujoco.MjData(model)
    V = scn.speed if speed is None else speed
    data.userdata[:] = coupling.pack(model, info, tab, speed=V, method=scn.method, mu=scn.mu,
                                     grid=scn.grid, flex=scn.flexibility, march=scn.march,
                                     gap_table=gtab, exact_ftol=scn.exact_ftol_used)
    y_init = scn.y0_m if y0 is None else y0
    data.qpos[:] = builder.initial_qpos(model, info, tab, y_init, yaw_init=scn.yaw0_rad,
                                        carbody_y=y_init if scn.release == "vehicle" else 0.0)
    data.qvel[:] = 0.0
    r0 = tab.r0
    for w in range(info.n_wheelsets):
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"spin{w}")
        if sid >= 0:
            data.qvel[model.jnt_dofadr[sid]] = V / r0
    jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in info.wheelsets]
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "carbody")
    mujoco.mj_forward(model, data)
    return Sim(scn, model, data, info, tab, [int(model.jnt_qposadr[j]) for j in jid],
               [int(model.jnt_dofadr[j]) for j in jid],
               int(model.jnt_qposadr[cid]) if cid >= 0 else None,
               int(model.jnt_dofadr[cid]) if cid >= 0 else None)


def _yaw(q):
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


class _Progress:
    def __init__(self, total: float, enabled: bool, label: str = ""):
        self.total, self.enabled, self.label = total, enabled, label
        self.last = -1

    def __call__(self, t: float):
        if not self.enabled:
            return
        pct = int(100 * min(t / self.total, 1.0)) if self.total > 0 else 100
        if not sys.stderr.isatty():
            pct = pct // 10 * 10           # logs: one line per 10 %
        if pct != self.last:
            self.last = pct
            bar = "#" * (pct // 4) + "-" * (25 - pct // 4)
            end = "" if sys.stderr.isatty() else "\n"
            sys.stderr.write(f"\r{self.label} [{bar}] {pct:3d}%  t = {t:6.2f} s{end}")
            if pct >= 100 and sys.stderr.isatty():
                sys.stderr.write("\n")
            sys.stderr.flush()


def simulate(sim: Sim, duration: float, *, log_dt: float | None = None, progress: bool = False,
             record: bool = True, stop_on_status: bool = True) -> tuple[dict, str, str]:
    """Integrate ``duration`` seconds (callback must be installed). Returns (series, status, why)."""
    m, d = sim.model, sim.data
    dt = m.opt.timestep
    log_dt = log_dt or sim.scenario.log_dt_s
    every = max(1, int(round(log_dt / dt)))
    nlog = int(duration / (every * dt)) + 1
    V = float(d.userdata[coupling.H_V])
    nws = sim.info.n_wheelsets
    if nws > coupling.MAX_WS:   # the series and the coupling's outputs hold MAX_WS wheelsets
        raise ValueError(f"{nws} wheelsets: the runner logs at most {coupling.MAX_WS}")
    buf = series.Series(nlog, m.nbody - 1, record)
    ws_qadr = np.array(sim.ws_qadr[:nws], dtype=np.int64)
    car_qadr = -1 if sim.car_qadr is None else int(sim.car_qadr)
    vx_adr = int(sim.car_dadr if sim.car_dadr is not None else sim.ws_dadr[0])
    act = d.act if d.act.size else np.zeros(1)
    lifted_w = np.zeros(nws, dtype=np.bool_)
    bar = _Progress(duration, progress, sim.scenario.name)
    status, why = "ok", ""
    t_start = d.time
    i = 0
    lift_count = 0
    lift_y0 = np.full(nws, np.nan)          # |y| of each lifted wheelset where its lift began
    clearance = sim.table.flange_clearance
    single_steps = int(d.userdata[coupling.H_METHOD]) == coupling.METHODS["exact"]
    w_static = sim.info.total_mass * builder.G / (2 * nws)
    vmax = 50.0 * max(V / sim.table.r0, 10.0)
    complete = 0
    ud = d.userdata
    badqacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC]
    log_args = (d.qpos, d.qvel, act, d.xpos, d.xquat, ud, ws_qadr, car_qadr, vx_adr,
                float(sim.scenario.mu), vmax, 10.0 * w_static, buf.scalars, buf.contact, buf.mu,
                buf.contact_pos, buf.hidden, buf.body_pos, buf.body_quat, lifted_w)
    passive = coupling.load_callback()._passive_cb.address
    adr = (stepping.addresses(m, d) if stepping.available() and stepping.same_library(passive)
           else None)
    n_chunk = stepping.chunk(every, single_steps, CHUNK)
    done = np.zeros(1, dtype=np.int64)     # samples the compiled loop has logged
    try:
        while True:
            # log the current state (the kernels are re-run at this state for the contact outputs)
            if adr is not None and lift_count == 0 and badqacc.number == 0:
                # the compiled loop logs and steps on while the samples are quiet, and returns
                # the first one that is not (or the chunk's last): the same samples and steps
                i, nout, health, _ = stepping.advance(adr, done, every, single_steps, i, nlog,
                                                      n_chunk, t_start, V, *log_args)
            else:
                nout, health = series.log_sample(i, d.time - t_start, V * d.time, *log_args)
            bar(d.time - t_start)
            complete = i + 1             # row i fully logged
            # status checks; a sample with nothing flagged (the usual case) skips them: each
            # branch below needs a flag, an outside wheelset, a lift or a MuJoCo warning
            quiet = (health == 0 and nout == 0 and lift_count == 0 and ud[coupling.H_FAIL] <= 0.0
                     and ud[coupling.H_STATUS] <= 0.0 and badqacc.number == 0)
            fail = None if quiet else coupling.failure(ud)
            if quiet:
                pass
            elif fail is not None:
                status, why = "diverged", _failure_reason(fail, d.time, dt)
            elif health & series.NONFINITE:
                status, why = "diverged", f"{NUMERICAL}: non-finite state at t = {d.time:.4f} s"
            elif badqacc.number > 0:
                status, why = "diverged", f"{NUMERICAL}: MuJoCo bad acceleration (mjWARN_BADQACC) at t = {d.time:.4f} s"
            elif health & series.TOO_FAST:
                status, why = "diverged", f"{NUMERICAL}: velocity beyond physical bounds at t = {d.time:.4f} s"
            elif health & series.FN_EXPLOSION:
                status, why = ("diverged", f"{NUMERICAL}: a normal force exceeds 10x the static wheel load at "
                               f"t = {d.time:.4f} s (a force explosion: numerical instability, or an impact)")
            elif nout > 0 or ud[coupling.H_STATUS] > 0:   # now, or at any step since the last log
                if lift_count > 0 and float(np.nanmax(lift_y0)) < clearance:
                    # off both rails at the last logs, its lift begun inside the flange clearance: it
                    # was thrown off the table without climbing a flange (a blow-up, _lift_status)
                    status, why = "diverged", (
                        f"{NUMERICAL}: a wheelset left the contact table at t = {d.time:.4f} s after "
                        f"{1e3 * lift_count * every * dt:.1f} ms off both rails, lifted at |y| = "
                        f"{1e3 * float(np.nanmax(lift_y0)):.2f} mm within the flange clearance "
                        f"({1e3 * clearance:.2f} mm): it cannot have climbed a flange")
                else:
                    status, why = "derailed", (f"a wheelset left the contact table (|y| > "
                                               f"{abs(sim.table.y0):.4f} m) at t = {d.time:.4f} s")
            else:
                if lifted_w.any():
                    lift_count += 1
                    y_now = np.abs(buf.scalars[i, 2:2 + nws])
                    lift_y0 = np.where(lifted_w & np.isnan(lift_y0), y_now, lift_y0)
                else:
                    lift_count, lift_y0 = 0, np.full(nws, np.nan)
                if lift_count * every * dt > 0.05:
                    status, why = _lift_status(float(np.nanmax(lift_y0)), clearance, d.time)
            if (status != "ok" and stop_on_status) or i + 1 >= nlog:
                break
            if single_steps:
                for _ in range(every):
                    mujoco.mj_step(m, d)
                    if d.userdata[coupling.H_FAIL] > 0.0:
                        break                     # log this state and stop (status above)
            else:
                mujoco.mj_step(m, d, nstep=every)
            i += 1
    except KeyboardInterrupt:              # Ctrl-C: keep the rows logged so far
        complete = max(complete, int(done[0]))
        status, why = "interrupted", (f"interrupted by the user (Ctrl-C) at t = {d.time - t_start:.4f} s "
                                      f"of {duration:g} s; the outputs hold the run until then")
    ser = buf.as_dict(max(complete, 1))
    if progress and status != "ok":
        sys.stderr.write(f"\n{sim.scenario.name}: {status}: {why}\n")
    return ser, status, why


#: Samples the compiled loop logs at most before it hands back to Python (progress, Ctrl-C):
#: 0.1 s simulated at the default log interval (fewer where they span more than
#: sim.stepping.STEP_BUDGET steps).
CHUNK = 20

#: Prefix of the reason of a run stopped by a numerical blow-up.
NUMERICAL = "numerical: try a smaller dt"


def _lift_status(y_lift: float, clearance: float, t: float) -> tuple[str, str]:
    """Status of a wheelset off both rails for > 50 ms, lifted at ``|y| = y_lift``. On straight
    ideal track a wheelset can only leave both rails by climbing a flange, i.e. its lift begins
    with its lateral displacement beyond the flange clearance: that is a derailment. Lifted
    inside the clearance it cannot have climbed (wherever it drifts afterwards): the
    integration blew up (e.g. a step too large for the contact stiffness)."""
    if y_lift < clearance:
        return "diverged", (f"{NUMERICAL}: a wheelset off both rails for > 50 ms at t = {t:.4f} s, "
                            f"lifted at |y| = {1e3 * y_lift:.2f} mm within the flange clearance "
                            f"({1e3 * clearance:.2f} mm): it cannot have climbed a flange")
    return "derailed", (f"a wheelset off both rails for > 50 ms at t = {t:.4f} s (flange climb: "
                        f"lifted at |y| = {1e3 * y_lift:.2f} mm, beyond the flange clearance "
                        f"{1e3 * clearance:.2f} mm)")


def _failure_reason(f: dict, t: float, dt: float) -> str:
    what = ("exact solver did not converge" if f["method"] == "exact"
            else f"creep-force method {f['method']!r} returned a non-finite force")
    side = ("left", "right")[f["side"]]
    point = ("tread", "flange")[f["point"]]
    return (f"{what} at t = {t:.5f} s (in the last step of {dt:g} s or at this state; "
            f"{f['count']} contact evaluation(s) failed; first: wheelset {f['wheelset']} {side} "
            f"{point}, a = {f['a']:.4g} m, b = {f['b']:.4g} m, fn = {f['fn']:.4g} N, "
            f"xi = {f['xi']:.4g}, eta = {f['eta']:.4g}, phi = {f['phi']:.4g} 1/m); no tangential "
            "force was applied there")


def summarize(sim: Sim, ser: dict, status: str, why: str, wall: float) -> dict:
    scn = sim.scenario
    V = scn.speed
    t = ser["t"]
    nws = sim.info.n_wheelsets
    per = [analysis.oscillation(t, ser["wheelset_y"][:, w], V) for w in range(nws)]
    rates = [p["growth_rate_per_s"] for p in per]
    worst = int(np.nanargmax(rates)) if np.any(np.isfinite(rates)) else 0
    g = per[worst]
    y = ser["wheelset_y"][:, :nws]
    amp0 = abs(scn.y0_m) if scn.y0_m else float(np.nanmax(np.abs(y[: max(2, len(t) // 10)])))
    tail = y[int(0.8 * len(t)):] if len(t) > 10 else y
    # final amplitude: half the peak-to-peak range over the last 20 % (never above max |y|)
    amp_end = (float(np.nanmax(0.5 * (np.nanmax(tail, axis=0) - np.nanmin(tail, axis=0))))
               if tail.size and np.any(np.isfinite(tail)) else math.nan)
    rate = g["growth_rate_per_s"]
    late = g["growth_rate_late_per_s"]
    # stable: the late motion decays and ends below the initial offset, or it has died out
    decays = (late < 0.0) if math.isfinite(late) else (math.isfinite(rate) and rate < 0.0)
    stable = bool(status == "ok" and ((decays and amp_end < amp0) or amp_end < 0.5 * amp0))
    verdict, verdict_reason = _verdict(status, why, stable, g["frequency_hz"],
                                       float(t[-1]) if len(t) else 0.0)
    if verdict == "undetermined":
        stable = None
    fn = ser["fn"]
    def nanmaxabs(a):
        a = np.abs(a)
        return float(np.nanmax(a)) if np.any(np.isfinite(a)) else math.nan
    rr = (1, 1, 0) if nws == 2 else (0, 1, 0)
    summary = {
        "scenario": scn.name,
        "scene": {"vehicle": scn.options.vehicle, "spin": scn.options.spin,
                  "spin_inertia_scale": scn.options.spin_inertia_scale,
                  "vertical": scn.options.vertical, "suspension": scn.options.suspension,
                  "link_friction": scn.options.link_friction,
                  "spring_friction": scn.options.spring_friction, "profiles": scn.profiles,
                  "table": sim.table.description},
        # profiles = "files": each file's path and SHA-256, the settings, the table's cache key
        **({"profile_files": own_profiles.record(scn.profile_files())} if scn.profiles == "files" else {}),
        "stable": stable,
        # "stable" | "unstable" | "undetermined" (too short a run, or it did not end "ok")
        "verdict": verdict,
        "verdict_reason": verdict_reason,
        "growth_rate_per_s": rate,
        "growth_rate_per_wheelset": rates,
        "growth_rate_late_per_s": late,
        "wavelength_m": g["wavelength_m"],
        "frequency_hz": g["frequency_hz"],
        "max_abs_wheelset_y_m": nanmaxabs(y),
        "final_amplitude_m": amp_end,
        "status": status,
        "status_reason": why,
        "method": scn.method,
        "contact": scn.contact,
        # contact evaluations where the gap method found no patch in its sampled gap (Hertz used)
        "contact_fallbacks": coupling.fallbacks(sim.data.userdata),
        # evaluations whose hidden contact point sat on the last node of its search window
        # (0: the window held every loaded hidden point; more: widen it, sim.coupling.pack)
        "hidden_window_edge_hits": coupling.hidden_edge_hits(sim.data.userdata),
        "grid": list(scn.grid),
        # FASTSIM's options where the scene's method takes them (null otherwise)
        "flexibility": scn.flexibility if scn.takes_fastsim_options() else None,
        "march": scn.march if scn.takes_fastsim_options() else None,
        # method "exact": TANG's force-step stopping test applied, in mu fn (0: the max-step
        # test alone)
        "exact_ftol": scn.exact_ftol_used if scn.method == "exact" else None,
        "speed_kmh": scn.speed_kmh,
        "conicity": scn.conicity if scn.profiles in ("cone", "study") else None,
        "mu": scn.mu,
        "dt": sim.model.opt.timestep,
        "integrator": scn.options.integrator,
        "y0_m": scn.y0_m,
        "release": scn.release,
        # the scenario's overrides of the vehicle's parameter file ({} = models/two_axle/params.toml)
        "params": dict(scn.params),
        # the elastic constants the contact mechanics used (sim.recompute solves with the same)
        "contact_E_Pa": float(sim.info.params["contact"]["E"]),
        "contact_nu": float(sim.info.params["contact"]["nu"]),
        "wall_s": wall,
        "simulated_s": float(t[-1]) if len(t) else 0.0,
        # simulated seconds per wall-clock second of the whole run (stepping, logging, checks)
        "realtime_factor": (float(t[-1]) / wall) if len(t) and wall > 0 else math.nan,
        "peak_fn_N": nanmaxabs(fn),
        "peak_fn_hidden_N": nanmaxabs(ser["fn_hidden"]) if "fn_hidden" in ser else math.nan,
        "peak_fx_N": nanmaxabs(ser["fx"]),
        "peak_fy_N": nanmaxabs(ser["fy"]),
        "peak_mz_Nm": nanmaxabs(ser["mz"]),
        "peak_fy_right_rear_N": nanmaxabs(ser["fy"][:, rr[0], rr[1], rr[2]]),
        "static_wheel_load_N": sim.info.total_mass * builder.G / (2 * nws),
        # vertical wheel load Q over every contact (both table points and the hidden one; 0: the
        # wheel lifted), dQ/Q0 and Y/Q after the start-up (sim.analysis.wheel_load_summary)
        "wheel_load_from_s": analysis.STARTUP_S,
        **analysis.wheel_load_summary(ser, sim.info.total_mass * builder.G / (2 * nws), nws,
                                      skip_s=analysis.STARTUP_S),
    }
    return summary


@contextlib.contextmanager
def atomic_path(path: pathlib.Path):
    """A temporary name beside ``path`` to write to; renamed to ``path`` when the block ends
    normally, removed otherwise (so ``path`` is complete or absent, never partial)."""
    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


#: Oscillation cycles a run must cover for a stability verdict: one cycle cannot tell a
#: decaying from a growing motion (its peaks are the initial release's, not the mode's).
MIN_CYCLES = 2.0


def _verdict(status: str, why: str, stable: bool, frequency_hz: float, simulated_s: float):
    """(verdict, reason) of a run (:data:`MIN_CYCLES`)."""
    if status == "derailed":
        return "unstable", f"derailed: {why}"
    if status != "ok":
        return "undetermined", f"the run ended {status!r}: {why}"
    cycles = frequency_hz * simulated_s if math.isfinite(frequency_hz) else 0.0
    if cycles < MIN_CYCLES:
        return "undetermined", (f"{simulated_s:g} s cover {cycles:.2g} oscillation cycles "
                                f"(at least {MIN_CYCLES:g} are needed to tell growth from decay): "
                                "run longer")
    return ("stable" if stable else "unstable"), f"{cycles:.3g} cycles in {simulated_s:g} s"


def write_outputs(out_dir: pathlib.Path, sim: Sim, ser: dict, summary: dict) -> None:
    """timeseries.npz, then summary.json, then the figure; each complete under its name."""
    out_dir.mkdir(parents=True, exist_ok=True)
    names = np.array([mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_BODY, b)
                      for b in range(1, sim.model.nbody)])
    with atomic_path(out_dir / "timeseries.npz") as tmp:
        with open(tmp, "wb") as f:
            np.savez_compressed(f, body_names=names, **ser)
    with atomic_path(out_dir / "summary.json") as tmp:
        tmp.write_text(json.dumps(_jsonable(summary), indent=2) + "\n")
    try:
        from viz.figures import wheelset_lateral
        title = (f"{summary['scenario']}: {summary['method']}, {summary['speed_kmh']:g} km/h"
                 + (f", conicity {summary['conicity']:g}" if summary.get("conicity") else "")
                 + f" [{summary['status']}]")
        with atomic_path(out_dir / "wheelset_y.png") as tmp:
            wheelset_lateral(ser["t"], ser["wheelset_y"][:, :sim.info.n_wheelsets], tmp, title=title)
    except Exception as e:  # a figure must never lose the run's data
        sys.stderr.write(f"figure not written: {e}\n")


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def run(scn: Scenario, out_dir: str | pathlib.Path | None = None, *, progress: bool = False,
        record: bool = True) -> tuple[dict, dict]:
    """Run ``scn``; write outputs to ``out_dir`` (if given). Returns (summary, series)."""
    sim = prepare(scn)
    coupling.load_callback()       # its compilation (or cache load) stays out of wall_s
    series.warm_up()
    stepping.warm_up()
    t0 = time.perf_counter()
    with coupling.installed():
        ser, status, why = simulate(sim, scn.duration_s, progress=progress, record=record)
    wall = time.perf_counter() - t0
    summary = summarize(sim, ser, status, why, wall)
    if summary["hidden_window_edge_hits"]:
        ud = sim.data.userdata
        win_mm = 1e3 * ud[coupling.H_HWIN] * ud[coupling.H_DY]
        sys.stderr.write(f"warning: {scn.name}: {summary['hidden_window_edge_hits']} contact "
                         "evaluations found a hidden contact point on the last node of its "
                         f"{win_mm:.2g} mm search window; its load may have been cut off there "
                         "(a load or profile beyond what the window was sized for: widen "
                         "hidden_window in sim.coupling.pack)\n")
    if out_dir is not None:
        write_outputs(pathlib.Path(out_dir), sim, ser, summary)
    return summary, ser
