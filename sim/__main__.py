"""Command line: ``python -m sim {run, recompute, critical-speed, linear, dt-study, max-dt, study,
element-loop, bifurcation, geometry, sweep} ...``.

Exit codes: 0 the run(s) ended "ok" (or the command finished); 2 bad input (one line
"error: ..." on stderr, nothing run); 3 a run ended "derailed"; 4 a run ended "diverged"
(numerical blow-up or a failed creep-force solve); 130 interrupted (Ctrl-C). With 3, 4 and 130
every output computed so far is still written (files appear under their names only complete).
Set SIM_TRACEBACK=1 to get the full traceback of an input error.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys

from . import scenario


def _runner():
    """sim.runner, imported on first use: it loads the force callback, whose numba cfunc compiles
    on import (minutes on a cold cache), so that ``--help`` and input errors stay instant."""
    from . import runner
    return runner

HERE = pathlib.Path(__file__).resolve().parent
STUDY = ("study_0.18", "study_0.40", "study_0.05")


#: Exit code of a finished run by its status (module doc).
EXIT_OK, EXIT_INPUT, EXIT_DERAILED, EXIT_DIVERGED, EXIT_INTERRUPTED = 0, 2, 3, 4, 130
EPILOG = ("exit codes: 0 ok; 2 bad input (one line 'error: ...' on stderr); 3 a run ended "
          "'derailed'; 4 a run ended 'diverged' (numerical blow-up or failed creep-force solve; "
          "outputs are still written for 3 and 4); 130 interrupted (Ctrl-C; what was computed is written)")


def exit_code(status: str) -> int:
    """The exit code of a run that ended with ``status``."""
    return {"ok": EXIT_OK, "derailed": EXIT_DERAILED,
            "interrupted": EXIT_INTERRUPTED}.get(status, EXIT_DIVERGED)


def _print_summary(s: dict) -> None:
    keys = ("scenario", "status", "status_reason", "stable", "verdict", "verdict_reason", "growth_rate_per_s", "wavelength_m", "frequency_hz",
            "max_abs_wheelset_y_m", "peak_fy_N", "wall_s", "simulated_s")
    print(json.dumps({k: s.get(k) for k in keys}, default=str))


def _param_overrides(items) -> dict:
    """``--param hanger.length=0.3`` (repeatable) as ``{"params.hanger.length": 0.3}``."""
    over = {}
    for it in items or ():
        k, sep, v = it.partition("=")
        try:
            val = float(v)
        except ValueError:
            val = None
        if not sep or "." not in k or val is None:
            raise ValueError(f"--param must be SECTION.KEY=NUMBER (a number of "
                             f"models/two_axle/params.toml, e.g. hanger.length=0.3), got {it!r}")
        over[scenario.PARAMS_PREFIX + k.strip()] = val
    return over


def _load(a, **over):
    """The scenario of ``a.scenario`` with ``--param`` and the other given overrides."""
    scn = scenario.load(a.scenario)
    over = {**_param_overrides(getattr(a, "param", None)), **over}
    return scn.replace(**over).validate() if over else scn


def _out(a, scn, suffix: str = "") -> pathlib.Path:
    """``--out``, or ``out/<scenario name><parameter overrides><suffix>``: runs of one scenario
    with different ``--param`` values do not overwrite each other. The folder is created here,
    before anything runs, so that a bad path is an input error and not a lost run."""
    if a.out:
        out = pathlib.Path(a.out)
    else:
        tag = "".join(f"_{k}={v:g}" for k, v in scn.params)
        out = pathlib.Path(f"out/{scn.name}{tag}{suffix}")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK):
        raise ValueError(f"--out {out} is not writable")
    return out


def _at_least(name: str, value, lo) -> None:
    if value is None or not value >= lo:
        raise ValueError(f"{name} must be >= {lo:g}, got {value!r}")


def _positive(name: str, value) -> None:
    if value is None or not (value > 0 and value < float("inf")):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def cmd_run(a) -> int:
    _at_least("--log-every", a.log_every, 1)
    _at_least("--patch-every", a.patch_every, 0)
    over = {}
    if a.method:
        over["method"] = a.method
    if a.speed_kmh is not None:
        over["speed_kmh"] = a.speed_kmh
    if a.duration is not None:
        over["duration_s"] = a.duration
    if a.dt is not None:
        over["timestep"] = a.dt
    if a.integrator:
        over["integrator"] = a.integrator
    if a.mu is not None:
        over["mu"] = a.mu
    if a.exact_ftol is not None:
        over["exact_ftol"] = a.exact_ftol
    scn = _load(a, **over)
    out = _out(a, scn)
    s, _ = _runner().run(scn, out, progress=not a.quiet)
    s = json.loads((out / "summary.json").read_text())
    _print_summary(s)
    print(f"wrote {out}/summary.json, timeseries.npz, wheelset_y.png")
    if a.rrd:
        from viz.rerun_log import write_run_recording
        with _runner().atomic_path(out / "recording.rrd") as tmp:
            write_run_recording(out, path=tmp, log_every=a.log_every, patch_every=a.patch_every)
        print(f"wrote {out / 'recording.rrd'}")
    code = exit_code(s["status"])
    if code:
        print(f"{s['scenario']}: {s['status']}: {s.get('status_reason')} (exit code {code})", file=sys.stderr)
    return code


def cmd_recompute(a) -> int:
    from . import recompute
    kw = {}
    if a.methods:
        kw["methods"] = a.methods
    if a.exact_grid:
        kw["exact_grid"] = tuple(a.exact_grid)
    if a.extrapolate:
        kw["options"] = {"exact": {"extrapolate": True}}
    path = recompute.main(pathlib.Path(a.run_dir), force=a.force, name=a.name, **kw)
    print(f"wrote {path}")
    return 0


def cmd_critical(a) -> int:
    from . import stability
    scn = _load(a, **({"method": a.method} if a.method else {}))
    out = _out(a, scn, "_critical")
    res = stability.critical_speed(scn, out, mode=a.mode, progress=not a.quiet, criterion=a.criterion)
    print(json.dumps(res, indent=2, default=str))
    return 0


def cmd_linear(a) -> int:
    from . import stability
    scn = _load(a)
    out = _out(a, scn, "_linear")
    res = stability.linear_critical_speed(scn, out, progress=not a.quiet)
    print(json.dumps(res, indent=2, default=str))
    return 0


def cmd_dt(a) -> int:
    from . import numerics
    _at_least("--n", a.n, 1)
    _positive("--dt0", a.dt0)
    _positive("--duration", a.duration)
    scn = _load(a)
    out = _out(a, scn, "_numerics")
    for integ in a.integrators:
        res = numerics.dt_study(scn, integrator=integ, dt0=a.dt0, n=a.n, duration=a.duration,
                                out_dir=out, progress=not a.quiet)
        print(json.dumps(_runner()._jsonable(res), indent=1))
    return 0


def cmd_maxdt(a) -> int:
    from . import numerics
    _positive("--duration", a.duration)
    scn = _load(a)
    out = _out(a, scn, "_numerics")
    res = numerics.max_stable_dt(scn, duration=a.duration, integrators=tuple(a.integrators), out_dir=out,
                                 progress=not a.quiet)
    print(json.dumps({k: {kk: vv for kk, vv in v.items() if kk != "runs"} for k, v in res["integrators"].items()},
                     indent=1, default=str))
    modes = numerics.fastest_modes(scn)
    (out / "fastest_modes.json").write_text(json.dumps(modes, indent=1) + "\n")
    top = modes["modes"][0] if modes["modes"] else None
    if top is not None:
        print(f"RK4 stability limit of the linearised scene: {1e3 * modes['rk4_limit_s']:.3g} ms, set by "
              f"the mode lambda = {top['lambda_re']:.0f} {top['lambda_im']:+.0f}i 1/s ({', '.join(top['dofs'])}); "
              f"all in {out / 'fastest_modes.json'}")
    return 0


def cmd_study(a) -> int:
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in STUDY:
        scn = scenario.load(HERE / "scenarios" / f"{name}.toml")
        if a.method:
            scn = scn.replace(method=a.method).validate()
        if a.duration is not None:
            scn = scn.replace(duration_s=a.duration).validate()
        s, _ = _runner().run(scn, out / name, progress=not a.quiet)
        _print_summary(s)
        rows.append(s)
    code = max(exit_code(r["status"]) for r in rows)
    (out / "study_summary.json").write_text(json.dumps(_runner()._jsonable(rows), indent=2) + "\n")
    # hooks: the contact-demo curves (cheap) and, when present, the recompute comparison
    extras = () if a.no_extras else (("sim.contact_demo", "creep-force curves"),
                                     ("sim.recompute", "recompute comparison"))
    for mod, what in extras:
        try:
            m = __import__(mod, fromlist=["main"])
        except ModuleNotFoundError:
            continue
        try:
            m.main(out)
        except Exception as e:  # keep the study's results even if an add-on fails
            print(f"{mod} ({what}) failed: {e}", file=sys.stderr)
    print(f"wrote {out}/study_summary.json and one folder per scene")
    if code:
        bad = ", ".join(f"{r['scenario']} {r['status']}" for r in rows if r["status"] != "ok")
        print(f"study: {bad} (exit code {code})", file=sys.stderr)
    return code


PARAM_HELP = ("override a vehicle parameter of models/two_axle/params.toml, e.g. hanger.length=0.3 "
              "(repeatable; as a scenario's [params.<section>] table)")


def cmd_loop(a) -> int:
    from . import element_loop
    res = element_loop.loop(a.element, a.amplitude, load=a.load, dt=a.dt, periods=a.periods,
                            frequency=a.frequency)
    out = element_loop.write(res, a.out)
    meta = json.loads((out / "element.json").read_text())
    print(json.dumps({k: meta[k] for k in ("element", "k1_N_per_m", "k2_N_per_m", "fd_N", "load_N",
                                           "amplitude_m", "dt_s", "width_at_zero_N")}))
    print(f"wrote {out}/loop.csv, element.json, loop.png")
    return EXIT_OK


def cmd_bifurcation(a) -> int:
    from . import bifurcation
    from viz.figures import bifurcation_figure
    results = []
    for path in a.scenario:
        a1 = argparse.Namespace(**{**vars(a), "scenario": path,
                                   "out": str(pathlib.Path(a.out) / pathlib.Path(path).stem) if a.out else None})
        scn = _load(a1)
        res = bifurcation.analyse(scn, duration_s=a.duration, tol_kmh=a.tol,
                                  out_dir=_out(a1, scn, "_bifurcation"), progress=not a.quiet)
        results.append(res)
        print(json.dumps({k: res[k] for k in ("scenario", "critical_speed_from_release_kmh",
                                              "critical_speed_ramp_down_kmh",
                                              "critical_speed_study_criterion_kmh")}))
    if len(results) > 1 and a.out:
        bifurcation_figure(results, pathlib.Path(a.out) / "bifurcation.png")
        print(f"wrote {a.out}/bifurcation.png")
    return EXIT_OK


def cmd_geometry(a) -> int:
    from . import geometry_report, own_profiles
    pf = own_profiles.ProfileFiles(a.wheel, a.rail, a.wheel_right, a.rail_right, a.inclination,
                                   a.gauge, a.flange_back).check(prefix="")
    out = _out(a, None)
    meta = geometry_report.report(pf, out, progress=True)
    print(json.dumps({k: meta[k] for k in ("table", "lambda_e_2mm", "lambda_e_3mm", "lambda_e_4mm")}))
    print(f"wrote {out}/contact_table.npz, rolling_radius.csv, contact_points.csv, conicity.csv "
          "(+ .png), geometry.json")
    return EXIT_OK


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["sweep"]:          # its own parser (sim/sweep.py)
        from . import sweep
        return sweep.cli(argv[1:])
    ap = argparse.ArgumentParser(prog="python -m sim", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("sweep", help="parameter sweep on Dask: python -m sim sweep SWEEP.toml (see sim/sweep.py)")
    dt_help = (f"time step (s); overrides [run] dt_s; allowed (0, {scenario.MAX_DT_S['RK4']:g}] for RK4, "
               f"(0, {scenario.MAX_DT_S['Euler']:g}] for Euler (explicit creep forces; sim/scenario.py MAX_DT_S)")
    r = sub.add_parser("run", help="simulate one scenario TOML", epilog=EPILOG)
    r.add_argument("scenario", help="scenario file (TOML, sim/scenario.py; e.g. sim/scenarios/study_0.18.toml)")
    r.add_argument("--out", help="output folder (default out/<scenario name>[_<section.key>=<value> per --param])")
    r.add_argument("--method", choices=scenario.METHODS, help="creep-force method; overrides [run] method")
    r.add_argument("--speed-kmh", type=float, help="vehicle speed (km/h); overrides [run] speed_kmh")
    r.add_argument("--duration", type=float, help="simulated time (s); overrides [run] duration_s")
    r.add_argument("--dt", type=float, help=dt_help)
    r.add_argument("--integrator", choices=scenario.INTEGRATORS, help="MuJoCo integrator; overrides [run] integrator")
    r.add_argument("--mu", type=float, help=f"friction coefficient (1) in [{scenario.MU_RANGE[0]:g}, "
                   f"{scenario.MU_RANGE[1]:g}]; overrides [run] mu")
    r.add_argument("--exact-ftol", type=float,
                   help="method exact: TANG's force-step stopping test (mu fn) in [0, 1e-3]; 1e-4 "
                        "where not set, 0: the max-step test alone; overrides [run] exact_ftol")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    r.add_argument("--rrd", action="store_true", help="also write DIR/recording.rrd (Rerun)")
    r.add_argument("--log-every", type=int, default=1,
                   help="recording: log every N-th logged sample (N >= 1; samples are [run] log_dt_s apart, s)")
    r.add_argument("--patch-every", type=int, default=10,
                   help="recording: contact patches every N-th sample (0: none)")
    r.set_defaults(fn=cmd_run)
    rc = sub.add_parser("recompute", help="recompute one hunting cycle's creep forces with every "
                        "method against the exact solver (RUN_DIR/comparison.csv)")
    rc.add_argument("run_dir", help="folder of a finished run (timeseries.npz, summary.json)")
    rc.add_argument("--force", action="store_true",
                    help="compare even when the run has less than one full hunting cycle")
    rc.add_argument("--methods", nargs="+", metavar="METHOD",
                    help="methods to compare (default: every registered method)")
    rc.add_argument("--exact-grid", type=int, nargs=2, metavar=("MX", "MY"),
                    help="grid of the reference exact solves (default 40 40)")
    rc.add_argument("--extrapolate", action="store_true",
                    help="reference extrapolated from the exact grid and twice it (Richardson)")
    rc.add_argument("--name", default="comparison",
                    help="stem of the files written in RUN_DIR (default comparison; the "
                         "per-run figures for the default only)")
    rc.set_defaults(fn=cmd_recompute)
    c = sub.add_parser("critical-speed", help="time-domain critical speed (bisection on decay)")
    c.add_argument("scenario", help="scenario file (TOML); [critical_speed] gives v_lo_kmh, v_hi_kmh, tol_kmh, duration_s")
    c.add_argument("--out", help="output folder (default out/<scenario name>_critical)")
    c.add_argument("--method", choices=scenario.METHODS, help="creep-force method; overrides [run] method")
    c.add_argument("--mode", choices=("bisection", "ramp"), default="bisection")
    c.add_argument("--criterion", choices=("wheelsets", "lateral"), default="wheelsets",
                   help="wheelsets: the lateral wheelset motion must decay (the study's); lateral: "
                        "the carbody's lateral and yaw motion too")
    c.add_argument("--quiet", action="store_true", help="no progress output")
    c.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    c.set_defaults(fn=cmd_critical)
    li = sub.add_parser("linear", help="linear critical speed from eigenvalues (mjd_transitionFD)")
    li.add_argument("scenario", help="scenario file (TOML)")
    li.add_argument("--out", help="output folder (default out/<scenario name>_linear)")
    li.add_argument("--quiet", action="store_true", help="no progress output")
    li.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    li.set_defaults(fn=cmd_linear)
    t = sub.add_parser("dt-study", help="time-step convergence (dt, dt/2, ...) of one scenario")
    t.add_argument("scenario", help="scenario file (TOML)")
    t.add_argument("--out", help="output folder (default out/<scenario name>_numerics)")
    t.add_argument("--integrators", nargs="+", default=["RK4", "Euler"], choices=scenario.INTEGRATORS)
    t.add_argument("--dt0", type=float, default=1e-3, help="largest time step (s)")
    t.add_argument("--n", type=int, default=5, help="number of steps dt0, dt0/2, ...")
    t.add_argument("--duration", type=float, default=3.0, help="simulated time per run (s)")
    t.add_argument("--quiet", action="store_true", help="no progress output")
    t.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    t.set_defaults(fn=cmd_dt)
    x = sub.add_parser("max-dt", help="largest time step of each integrator with the same outcome as RK4 0.25 ms, and the "
                                      "RK4 limit the linearised scene's fastest modes set")
    x.add_argument("scenario", help="scenario file (TOML)")
    x.add_argument("--out", help="output folder (default out/<scenario name>_numerics)")
    x.add_argument("--duration", type=float, default=2.0, help="simulated time per run (s)")
    x.add_argument("--integrators", nargs="+", default=["RK4", "Euler"], choices=scenario.INTEGRATORS)
    x.add_argument("--quiet", action="store_true", help="no progress output")
    x.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    x.set_defaults(fn=cmd_maxdt)
    s = sub.add_parser("study", help="the reference study: three conicity scenes at 90 km/h", epilog=EPILOG)
    s.add_argument("--out", default="out", help="output folder (one sub-folder per scene)")
    s.add_argument("--method", choices=scenario.METHODS, help="creep-force method of every scene")
    s.add_argument("--duration", type=float, help="simulated time per scene (s); default the scenes' 10 s")
    s.add_argument("--no-extras", action="store_true", help="skip the contact demo and the recompute")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(fn=cmd_study)
    el = sub.add_parser("element-loop", help="force-displacement loop of one suspension element "
                        "as built in the default vehicle (sim/element_loop.py)")
    el.add_argument("element", choices=("link_lateral", "link_longitudinal", "leaf_spring"))
    el.add_argument("--amplitude", type=float, required=True, help="displacement amplitude (m)")
    el.add_argument("--load", type=float, help="hanger tension or spring load (N); default static")
    el.add_argument("--dt", type=float, default=2.5e-4, help="integration step (s)")
    el.add_argument("--periods", type=int, default=2, help="periods of the sinusoid")
    el.add_argument("--frequency", type=float, default=0.1, help="frequency of the sinusoid (Hz)")
    el.add_argument("--out", required=True, help="output folder")
    el.set_defaults(fn=cmd_loop)
    bf = sub.add_parser("bifurcation", help="critical speeds from a small and a large release and "
                        "from a ramp-down; limit-cycle amplitude against speed (sim/bifurcation.py)")
    bf.add_argument("scenario", nargs="+", help="scenario file(s) (TOML); [critical_speed] v_lo_kmh, "
                    "v_hi_kmh bound the speeds (at most 200 km/h)")
    bf.add_argument("--out", help="output folder (one sub-folder per scenario and, for several, a "
                    "combined bifurcation.png; default out/<scenario name>_bifurcation)")
    bf.add_argument("--duration", type=float, default=12.0, help="simulated time per run (s)")
    bf.add_argument("--tol", type=float, default=1.0, help="bisection tolerance (km/h)")
    bf.add_argument("--quiet", action="store_true", help="no progress output")
    bf.add_argument("--param", action="append", metavar="SECTION.KEY=VALUE", help=PARAM_HELP)
    bf.set_defaults(fn=cmd_bifurcation)
    from . import own_profiles as op
    ge = sub.add_parser("geometry", help="contact geometry of a wheel and a rail profile file: contact "
                        "table, rolling-radius difference, contact points, equivalent conicity (EN 15302)")
    ge.add_argument("wheel", help="wheel profile file (.prw, .whl)")
    ge.add_argument("rail", help="rail profile file (.prr, .ban)")
    ge.add_argument("--wheel-right", metavar="FILE", help="another right wheel (its own outward coordinates)")
    ge.add_argument("--rail-right", metavar="FILE", help="another right rail (its own outward coordinates)")
    ge.add_argument("--inclination", type=float, default=0.0, metavar="RAD",
                    help="the rails' cant applied to the rail files (default 0: files as laid; 1:40 is 0.025)")
    ge.add_argument("--gauge", type=float, default=op.DEFAULT_GAUGE, metavar="M",
                    help=f"gauge 14 mm below the top of rail (default {op.DEFAULT_GAUGE:g})")
    ge.add_argument("--flange-back", type=float, default=op.DEFAULT_FLANGE_BACK, metavar="M",
                    help=f"flange-back distance (default {op.DEFAULT_FLANGE_BACK:g})")
    ge.add_argument("--out", required=True, metavar="DIR", help="output folder (sim/geometry_report.py lists its files)")
    ge.set_defaults(fn=cmd_geometry)
    a = ap.parse_args(argv)
    try:
        return a.fn(a)
    except (ValueError, OSError) as e:     # bad input (scenario, options, paths): one line
        if os.environ.get("SIM_TRACEBACK"):
            raise
        print(f"error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:              # outside a run's integration (which keeps its outputs)
        print("interrupted (Ctrl-C); files being written were left under their temporary names "
              "and removed", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
