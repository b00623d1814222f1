"""Recompute one hunting cycle's creep forces with every method (the reference study's comparison).

Szeszycki, Bryk & Stefańska (Rail Vehicles 2024, 1-2:21-29, sec. 4-6) took the contact
conditions of one hunting cycle from a running-stability simulation (semi-axes, normal force,
creepages and spin of each contact at each instant) and recomputed the tangential forces of the
right rear wheel with FASTSIM and with CONTACT (Kalker's exact theory) *without feedback into
the simulation*; Figs. 9-11 compare Fx and Fy along the cycle at conicities 0.18, 0.4 and 0.05,
Fig. 12 the traction and the adhesion/slip map at the instant of peak lateral force.

:func:`main` does the same from a finished run directory (``timeseries.npz`` +
``summary.json``, docs/run_folder.md):

1. **Cycle.** The first full cycle of the rear wheelset's lateral displacement
   ``wheelset_y[:, 1]`` after the release transient: from its first up-crossing of the track
   centre line (y = 0) to the next one (linear interpolation between samples; any level gives
   one full period, and y = 0 is not biased by a mean taken over a growing, decaying or
   incomplete record like the record's own mean would be; crossings only count when the
   signal has left a band of ±5 % of its largest excursion in between, so noise around zero
   does not start a cycle). A record with fewer than two such up-crossings holds no full
   hunting cycle (the run stopped early, e.g. derailed or diverged, or the motion died out
   within one cycle): it is refused (ValueError), since the study's comparison is over one
   cycle and any other window is not comparable with Figs. 9-11; ``force=True``
   (``python -m sim recompute --force``) compares the whole record instead, and says so.
   ``cycle=(t0, t1)`` overrides. A run that did not end "ok" is compared with a warning on
   stderr, and its status is recorded in ``comparison.json`` (``run_status``, ...).
2. **Inputs.** ``a, b, fn, xi, eta, phi, mu`` of the contact ``contact`` (default
   ``(1, 1, "auto")``, the study's right rear wheel) at every logged step inside the cycle with
   ``fn > 0`` (at most ``max_steps``, evenly thinned). ``"auto"`` takes, per step, the wheel's
   contact point carrying the larger normal force: on real (e.g. worn) profiles the contact
   jumps between points 0 and 1 as the wheelset moves across; with one point per wheel (cone
   scenes) it is point 0 throughout. The point used per step is kept in ``comparison.npz``.
3. **Methods.** Every method registered in :mod:`wheelrail` (or ``methods``), through the one
   public entry :func:`wheelrail.creep_forces`: FASTSIM on the run's grid (summary ``grid``,
   default 20 x 20), the exact solver on ``EXACT_GRID``. Each method is warmed up once (numba
   JIT stays out of the timings), then timed call by call over the whole cycle, all methods
   on the same inputs in the same process: ``us_per_call`` is the median wall time of one
   public call, including input validation and, for discretising methods, the traction maps.
4. **Reference.** ``"exact"`` (Kalker's variational theory, the class of CONTACT).

Writes into ``run_dir``: ``comparison.csv`` (one row per method: ``method, fx_max_err_N,
fy_max_err_N, fx_rms_err_N, fy_rms_err_N, us_per_call``, errors against the reference),
``comparison.json`` (cycle, reference, grids, inputs range, relative errors, peak instant),
``comparison.npz`` (times, inputs, forces of every method), ``comparison_forces.png``
(Figs. 9-11 analogue) and ``comparison_patch.png`` (Fig. 12 analogue: FASTSIM and the
reference side by side at the instant of the reference's peak |Fy|). The run's own method is
recomputed with the run's FASTSIM flexibility and march (``summary.json``). ``name`` other than
``"comparison"`` writes ``<name>.csv``, ``.json``, ``.npz`` and no per-run figures.

:func:`summarize` gathers several run directories (one per conicity scene) into
``<name>_summary.md`` and ``<name>_summary.png``.
"""
from __future__ import annotations

import csv
import json
import pathlib
import sys
import time

import numpy as np

import wheelrail
from viz.run_folder import read_run

REFERENCE = "exact"
#: Exact-solver grid over the patch's bounding box (mx along x, my along y).
EXACT_GRID = (40, 40)
DEFAULT_GRID = (20, 20)
#: The study's right rear wheel: wheelset 1, side 1; point "auto" = per step the wheel's contact
#: point with the larger normal force (point 0 in runs with one contact point per wheel).
CONTACT = (1, 1, "auto")
COLUMNS = ("method", "fx_max_err_N", "fy_max_err_N", "fx_rms_err_N", "fy_rms_err_N",
           "us_per_call")
INPUTS = ("a", "b", "fn", "xi", "eta", "phi")
BAND = 0.05


class NoCycleError(ValueError):
    """The run's record holds less than one full hunting cycle (module doc, step 1)."""


def up_crossings(t, y, *, band=BAND):
    """Times of up-crossings of zero of ``y(t)`` with hysteresis: a crossing counts only once
    ``y`` has been below ``-band * max|y|`` since the last counted one and rises above
    ``+band * max|y|`` after it. Linear interpolation between the samples around the last sign
    change before the rise."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    if y.size < 3:
        return np.array([])
    thr = band * float(np.max(np.abs(y)))
    out = []
    state = 0
    for i in range(y.size):
        s = 1 if y[i] > thr else (-1 if y[i] < -thr else 0)
        if s == 0:
            continue
        if state == -1 and s == 1:
            j = i
            while j > 0 and y[j - 1] >= 0.0:       # back to the last sign change
                j -= 1
            if j == 0:
                continue
            t0, t1, y0, y1 = t[j - 1], t[j], y[j - 1], y[j]
            out.append(t0 - y0 * (t1 - t0) / (y1 - y0) if y1 != y0 else t0)
        state = s
    return np.array(out)


def pick_cycle(t, y):
    """``(t0, t1, how)``: the first full cycle of ``y`` (see module doc), or the whole record."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    fin = np.isfinite(y)
    if np.count_nonzero(fin) < 3:
        raise ValueError("wheelset_y has fewer than 3 finite samples: no cycle to pick")
    tc = up_crossings(t, y)
    if tc.size >= 2:
        return float(tc[0]), float(tc[1]), "first full cycle (up-crossing to up-crossing) of the rear wheelset's lateral displacement"
    return (float(np.nanmin(t)), float(np.nanmax(t)),
            f"whole record: fewer than two up-crossings of the rear wheelset's lateral displacement (found {tc.size})")


def cycle_inputs(ts, summary, *, contact=CONTACT, cycle=None, max_steps=150):
    """Inputs of one contact over one cycle: dict with ``t``, ``steps`` and ``a, b, fn, xi,
    eta, phi, mu`` arrays, plus ``cycle=(t0, t1)`` and ``how``."""
    w, s, p = contact
    t = np.asarray(ts["t"], float)
    if p == "auto":
        fn2 = np.nan_to_num(np.asarray(ts["fn"], float)[:, w, s, :], nan=-1.0)
        pts = np.argmax(fn2, axis=1)
    elif p in (0, 1):
        pts = np.full(t.size, int(p))
    else:
        raise ValueError(f"contact point must be 0, 1 or 'auto', got {p!r}")
    rows = np.arange(t.size)
    if cycle is None:
        t0, t1, how = pick_cycle(t, np.asarray(ts["wheelset_y"])[:, 1 if w == 1 else w])
    else:
        t0, t1 = (float(c) for c in cycle)
        if not t1 > t0:
            raise ValueError(f"cycle must be (t0, t1) with t1 > t0, got {cycle!r}")
        how = "given by the caller"
    vals = {k: np.asarray(ts[k], float)[rows, w, s, pts] for k in INPUTS}
    if "mu" in ts:
        mu = np.asarray(ts["mu"], float)[rows, w, s, pts]
    elif summary.get("mu") is not None:
        mu = np.full(t.size, float(summary["mu"]))
    else:
        raise ValueError("neither timeseries 'mu' nor summary 'mu' is available")
    sel = (t >= t0) & (t <= t1) & np.isfinite(mu) & (vals["fn"] > 0)
    for k in INPUTS:
        sel &= np.isfinite(vals[k])
    sel &= vals["a"] > 0
    sel &= vals["b"] > 0
    steps = np.nonzero(sel)[0]
    if steps.size == 0:
        raise ValueError(f"contact {contact} carries no load in the cycle [{t0:.4f}, {t1:.4f}] s")
    if steps.size > max_steps:
        steps = steps[np.unique(np.round(np.linspace(0, steps.size - 1, max_steps)).astype(int))]
    out = {k: v[steps] for k, v in vals.items()}
    out.update(t=t[steps], steps=steps, point=pts[steps], mu=mu[steps], cycle=(t0, t1), how=how,
               **elastic_constants(summary))
    return out


def elastic_constants(summary: dict) -> dict:
    """``{"E": Pa, "nu": -}`` the run's contact mechanics used (summary ``contact_E_Pa``,
    ``contact_nu``; runs before they were recorded used the parameter file's steel values, those
    of wheelrail.creep.E_STEEL, NU_STEEL)."""
    from wheelrail.creep import E_STEEL, NU_STEEL

    return {"E": float(summary.get("contact_E_Pa", E_STEEL)), "nu": float(summary.get("contact_nu", NU_STEEL))}


def _elastic(inp: dict) -> dict:
    """The ``E``, ``nu`` keyword arguments of ``creep_forces`` that ``inp`` carries (the run's)."""
    return {k: inp[k] for k in ("E", "nu") if k in inp}


def recompute(inp, methods, grids, options=None, failures=None):
    """Forces of every method at every input: {method: array (n, 3) of fx, fy, mz} and
    {method: us per call}. One warm-up call per method first (JIT compile, caches); each call
    is timed on its own and the median is reported (robust to other load on a shared machine).
    A call that fails (a solver that does not converge, an input outside a method's documented
    range: RuntimeError, ValueError) leaves NaN at that step and is counted in ``failures``
    ({method: {"count": n, "first": message}}) when a dict is given."""
    options = options or {}
    n = inp["t"].size
    el = _elastic(inp)
    forces, us = {}, {}
    for m in methods:
        g = grids.get(m, DEFAULT_GRID)
        opt = options.get(m, {})
        res = np.full((n, 3), np.nan)
        dt = np.full(n, np.nan)
        warm = False
        for i in range(n):
            args = [float(inp[k][i]) for k in INPUTS]
            mu = float(inp["mu"][i])
            try:
                if not warm:
                    wheelrail.creep_forces(*args, mu=mu, method=m, grid=g, **el, **opt)
                    warm = True
                t0 = time.perf_counter()
                r = wheelrail.creep_forces(*args, mu=mu, method=m, grid=g, **el, **opt)
                dt[i] = time.perf_counter() - t0
            except (RuntimeError, ValueError) as exc:
                if failures is not None:
                    f = failures.setdefault(m, {"count": 0, "first": f"t = {inp['t'][i]:.4f} s: {exc}"})
                    f["count"] += 1
                continue
            res[i] = (r.fx, r.fy, r.mz)
        us[m] = float(np.nanmedian(dt)) * 1e6 if np.any(np.isfinite(dt)) else float("nan")
        forces[m] = res
    return forces, us


def error_rows(forces, us, reference):
    """comparison.csv rows: errors of each method's fx, fy against the reference's, over the
    steps where every method gave a result."""
    ok = np.all([np.all(np.isfinite(f[:, :2]), axis=1) for f in forces.values()], axis=0)
    if not np.any(ok):
        raise ValueError("no step of the cycle where every method gave a result")
    ref = forces[reference][ok]
    rows = []
    for m in sorted(forces, key=lambda k: (k != reference, k)):
        d = forces[m][ok] - ref
        rows.append({"method": m,
                     "fx_max_err_N": float(np.max(np.abs(d[:, 0]))),
                     "fy_max_err_N": float(np.max(np.abs(d[:, 1]))),
                     "fx_rms_err_N": float(np.sqrt(np.mean(d[:, 0] ** 2))),
                     "fy_rms_err_N": float(np.sqrt(np.mean(d[:, 1] ** 2))),
                     "us_per_call": float(us[m])})
    return rows


def _scene_label(summary, run_dir):
    c = summary.get("conicity")
    return f"λ = {c:g}" if c else (summary.get("scenario") or pathlib.Path(run_dir).name)


def main(run_dir, methods=None, cycle=None, *, contact=CONTACT, grid=None,
         exact_grid=EXACT_GRID, max_steps=150, options=None, figures=True, quiet=False,
         force=False, name="comparison"):
    """Recompute one hunting cycle of ``run_dir`` with every method; returns the path of
    ``run_dir/<name>.csv``.

    ``methods``: method names (default: all registered); ``cycle``: ``(t0, t1)`` in s (default:
    the first full cycle, module doc); ``contact``: ``(wheelset, side, point)``, point 0, 1 or
    ``"auto"`` (module doc); ``grid``:
    FASTSIM grid (default: the run's, else 20 x 20); ``exact_grid``: the exact solver's grid;
    ``options``: {method: dict of extra ``creep_forces`` options} (``{"exact": {"extrapolate":
    True}}``: a reference extrapolated from ``exact_grid`` and twice it); ``force``: compare the
    whole record of a run that holds less than one full hunting cycle (module doc, step 1)
    instead of refusing it; ``name``: stem of the files written (``name.csv``, ``.json``,
    ``.npz``; the per-run figures are drawn for the default name only, the folder's summary
    figure ``name_summary.png`` for any).

    A folder without ``timeseries.npz`` whose sub-folders are runs (the output of
    ``python -m sim study --out DIR``) is compared run by run and gathered by :func:`summarize`
    into ``DIR/<name>_summary.md``, whose path is then returned.
    """
    from wheelrail import check_grid

    from .scenario import check_name
    exact_grid = check_grid(exact_grid, 2, 256)
    try:
        check_name(name)
    except ValueError:
        raise ValueError(f"name must be a plain file name (letters, digits, '._=+-', no '/' or "
                         f"'..'), got {name!r}") from None
    d = pathlib.Path(run_dir)
    if d.is_dir() and not (d / "timeseries.npz").exists():
        runs = sorted(p.parent for p in d.glob("*/timeseries.npz"))
        if runs:
            done = []
            for r in runs:
                try:
                    main(r, methods, cycle, contact=contact, grid=grid, exact_grid=exact_grid,
                         max_steps=max_steps, options=options, figures=figures, quiet=quiet,
                         force=force, name=name)
                    done.append(r)
                except NoCycleError as e:      # one short run does not stop the others
                    sys.stderr.write(f"recompute: skipped: {e}\n")
            if not done:
                raise NoCycleError(f"{d}: no run with a full hunting cycle to compare")
            text = summarize(done, d, name=name)
            if not quiet:
                print(text)
            return d / f"{name}_summary.md"
    run_dir, ts, summary = read_run(run_dir, required=("t", "wheelset_y") + INPUTS)
    registered = wheelrail.methods()
    if methods is None:
        methods = list(registered)
    bad = [m for m in methods if m not in registered]
    if bad:
        raise ValueError(f"methods must be among the registered {sorted(registered)}, got {bad}")
    reference = REFERENCE
    methods = [reference] + [m for m in methods if m != reference]
    g = tuple(grid) if grid is not None else tuple(summary.get("grid") or DEFAULT_GRID)
    grids = {m: g for m in methods}
    grids[REFERENCE] = tuple(exact_grid)
    options = _run_options(summary, options)
    status = summary.get("status")
    t_rec = np.asarray(ts["t"], float)
    sim_s = float(np.nanmax(t_rec)) if t_rec.size else 0.0
    run_note = ""
    if status is not None and status != "ok":
        run_note = (f"the run ended {status!r} at t = {sim_s:.3f} s ({summary.get('status_reason', '')}): "
                    "its contact conditions are those of a failed run")
        sys.stderr.write(f"recompute: warning: {run_dir}: {run_note}\n")
    inp = cycle_inputs(ts, summary, contact=contact, cycle=cycle, max_steps=max_steps)
    if cycle is None and inp["how"].startswith("whole record"):
        if not force:
            raise NoCycleError(
                f"{run_dir}: the record ({sim_s:.3f} s, run status {status or 'unknown'}) holds less than one "
                f"full hunting cycle ({inp['how']}); the study compares one cycle: give cycle=(t0, t1), "
                "or force=True (python -m sim recompute --force) to compare the whole record")
        sys.stderr.write(f"recompute: warning: {run_dir}: less than one full hunting cycle; "
                         "comparing the whole record (forced)\n")
    failures = {}
    forces, us = recompute(inp, methods, grids, options, failures)
    rows = error_rows(forces, us, reference)
    if failures and not quiet:
        for m, f in failures.items():
            sys.stderr.write(f"recompute: {m} failed at {f['count']} of {inp['t'].size} steps "
                             f"(left out of the errors), first: {f['first']}\n")

    csv_path = run_dir / f"{name}.csv"
    with open(csv_path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=COLUMNS)
        wr.writeheader()
        for r in rows:
            wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    ref = forces[reference]
    ipk = int(np.nanargmax(np.abs(ref[:, 1])))
    np.savez_compressed(run_dir / f"{name}.npz", t=inp["t"], steps=inp["steps"], point=inp["point"],
                        methods=np.array(methods), forces=np.stack([forces[m] for m in methods]),
                        **{k: inp[k] for k in INPUTS + ("mu",)})
    scale = {"fx": float(np.nanmax(np.abs(ref[:, 0]))), "fy": float(np.nanmax(np.abs(ref[:, 1])))}
    meta = {
        "run_dir": str(run_dir), "scene": _scene_label(summary, run_dir),
        "conicity": summary.get("conicity"), "speed_kmh": summary.get("speed_kmh"),
        "run_method": summary.get("method"), "contact": list(contact),
        "run_status": status, "run_status_reason": summary.get("status_reason"),
        "run_simulated_s": sim_s, "run_note": run_note, "forced_whole_record": bool(
            cycle is None and inp["how"].startswith("whole record")),
        "reference": reference, "reference_options": options.get(reference, {}),
        "options": options,
        "failures": failures,
        "cycle_s": list(inp["cycle"]), "cycle_how": inp["how"], "n_steps": int(inp["t"].size),
        "grids": {m: list(grids[m]) for m in methods},
        "inputs_range": {k: [float(np.min(inp[k])), float(np.max(inp[k]))] for k in INPUTS},
        "max_abs_phi_per_m": float(np.max(np.abs(inp["phi"]))),
        "reference_max_abs_N": scale,
        "relative_max_err": {r["method"]: {"fx": r["fx_max_err_N"] / scale["fx"] if scale["fx"] else None,
                                           "fy": r["fy_max_err_N"] / scale["fy"] if scale["fy"] else None}
                             for r in rows},
        "points_used": sorted({int(q) for q in inp["point"]}),
        "peak_fy": {"t_s": float(inp["t"][ipk]), "step": int(inp["steps"][ipk]),
                    "point": int(inp["point"][ipk]),
                    **{k: float(inp[k][ipk]) for k in INPUTS + ("mu",)},
                    "fy_N": {m: float(forces[m][ipk, 1]) for m in methods}},
        "rows": rows,
    }
    if figures and name == "comparison":
        meta["figures"] = _figures(run_dir, inp, forces, reference, grids, meta, ipk, options)
    (run_dir / f"{name}.json").write_text(json.dumps(meta, indent=2) + "\n")
    if not quiet:
        print(f"recompute {run_dir}: {inp['t'].size} steps of {meta['scene']} "
              f"[{inp['cycle'][0]:.3f}, {inp['cycle'][1]:.3f}] s, reference {reference}")
        for r in rows:
            print(f"  {r['method']:18s} Fx max/rms {r['fx_max_err_N']:9.1f} / {r['fx_rms_err_N']:8.1f} N"
                  f"   Fy max/rms {r['fy_max_err_N']:9.1f} / {r['fy_rms_err_N']:8.1f} N"
                  f"   {r['us_per_call']:10.1f} us/call")
    return csv_path


def _run_options(summary, options):
    """``options`` with the run's own FASTSIM settings (flexibility, march from summary.json)
    added for the run's method, so that its row is the force the simulation applied."""
    out = {m: dict(o) for m, o in (options or {}).items()}
    from .scenario import FASTSIM_OPTION_METHODS

    m = summary.get("method")
    if m in FASTSIM_OPTION_METHODS:
        run = {k: summary[k] for k, dflt in (("flexibility", "three"), ("march", "projection"))
               if summary.get(k) not in (None, dflt)}
        out[m] = {**run, **out.get(m, {})}
    return {m: o for m, o in out.items() if o}


def _figures(run_dir, inp, forces, reference, grids, meta, ipk, options):
    from viz.comparison_figures import force_curves, patch_comparison

    w, s, p = meta["contact"]
    where = ("right rear wheel" if (w, s) == (1, 1) else f"wheelset {w}, side {s}") + (
        f", point {p}" if p != "auto" else "")
    sp = f", {meta['speed_kmh']:g} km/h" if meta.get("speed_kmh") else ""
    spans = []
    pt, tt = inp["point"], inp["t"]
    dt = float(np.median(np.diff(tt))) if tt.size > 1 else 0.0
    i = 0
    while i < pt.size:
        if pt[i] == 1:
            j = i
            while j + 1 < pt.size and pt[j + 1] == 1:
                j += 1
            spans.append((tt[i] - 0.5 * dt, tt[j] + 0.5 * dt, "load on the second contact point"))
            i = j + 1
        else:
            i += 1
    f1 = force_curves(run_dir / "comparison_forces.png", inp["t"],
                      {m: (forces[m][:, 0], forces[m][:, 1]) for m in forces},
                      inputs={k: inp[k] for k in ("xi", "eta", "phi", "fn")}, reference=reference,
                      spans=spans if tuple(meta["contact"][2:]) == ("auto",) else None,
                      title=f"Tangential forces of the {where}, {meta['scene']}{sp}, one hunting "
                            f"cycle; reference {_reference_label(meta)}")
    args = [float(inp[k][ipk]) for k in INPUTS]
    maps = {}
    for m in ("fastsim", reference):
        if m in forces and m not in maps and np.isfinite(forces[m][ipk, 1]):
            maps[m] = wheelrail.creep_forces(*args, mu=float(inp["mu"][ipk]), method=m,
                                             grid=grids[m], **_elastic(inp), **options.get(m, {}))
    f2 = patch_comparison(run_dir / "comparison_patch.png", maps,
                          title=(f"{where}, {meta['scene']}, t = {inp['t'][ipk]:.3f} s (peak |Fy|): "
                                 f"ξ = {args[3]:.2e}, η = {args[4]:.2e}, φ = {args[5]:.3f} 1/m, "
                                 f"fn = {args[2] / 1e3:.1f} kN"))
    return [f1.name, f2.name]


def _reference_label(meta):
    """The reference and its grid, e.g. "exact 40×40" or "exact 40×40/80×80 extrapolated"."""
    g = meta.get("grids", {}).get(meta["reference"])
    lab = meta["reference"] + (f" {g[0]}×{g[1]}" if g else "")
    if g and meta.get("reference_options", {}).get("extrapolate"):
        lab += f"/{2 * g[0]}×{2 * g[1]} extrapolated"
    return lab


def read_csv(path):
    with open(path, newline="") as f:
        return [{k: (v if k == "method" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]


def summarize(run_dirs, out_dir, name="comparison"):
    """One table and one figure over several compared runs (one per conicity scene; their
    ``name.csv``, ``name.json``).

    Writes ``out_dir/name_summary.md`` (Markdown: per scene and method the errors in N and
    relative to the reference's peak, time per call, max |phi| and the reference) and
    ``out_dir/name_summary.png``; returns the Markdown text.
    """
    from viz.comparison_figures import error_summary

    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scenes, metas = {}, {}
    for d in run_dirs:
        d = pathlib.Path(d)
        meta = json.loads((d / f"{name}.json").read_text())
        rows = read_csv(d / f"{name}.csv")
        lab = meta["scene"]
        scenes[lab] = rows
        metas[lab] = meta
    order = sorted(scenes, key=lambda k: (metas[k].get("conicity") is None, metas[k].get("conicity") or 0))
    refs = {_reference_label(metas[k]) for k in order}
    lines = ["| scene | max abs(φ) (1/m) | reference peak abs(Fx), abs(Fy) (kN) | method | Fx max err (N) | "
             "Fy max err (N) | Fx RMS err (N) | Fy RMS err (N) | Fy max err / peak | µs per call |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for k in order:
        m = metas[k]
        pk = m["reference_max_abs_N"]
        for r in scenes[k]:
            rel = m["relative_max_err"][r["method"]]["fy"]
            lines.append(f"| {k} | {m['max_abs_phi_per_m']:.2f} | {pk['fx'] / 1e3:.2f}, {pk['fy'] / 1e3:.2f} "
                         f"| {r['method']} | {r['fx_max_err_N']:.0f} | {r['fy_max_err_N']:.0f} "
                         f"| {r['fx_rms_err_N']:.0f} | {r['fy_rms_err_N']:.0f} "
                         f"| {100 * rel:.1f} % | {r['us_per_call']:.1f} |" if rel is not None else
                         f"| {k} | {m['max_abs_phi_per_m']:.2f} | - | {r['method']} | {r['fx_max_err_N']:.0f} "
                         f"| {r['fy_max_err_N']:.0f} | {r['fx_rms_err_N']:.0f} | {r['fy_rms_err_N']:.0f} "
                         f"| - | {r['us_per_call']:.1f} |")
    notes = [f"{k}: {metas[k]['run_note']}" for k in order if metas[k].get("run_note")]
    text = ("Errors of each method against the reference "
            f"({', '.join(sorted(refs))}) over one hunting cycle of the right rear wheel "
            "(`python -m sim recompute RUN_DIR`).\n\n" + "\n".join(lines) + "\n")
    if notes:
        text += "\n" + "\n".join(f"Note: {n}." for n in notes) + "\n"
    (out_dir / f"{name}_summary.md").write_text(text)
    ref = metas[order[0]]["reference"]
    error_summary(out_dir / f"{name}_summary.png", {k: scenes[k] for k in order}, reference=ref,
                  title="Creep-force methods against the reference on the contact conditions of one hunting cycle")
    return text


if __name__ == "__main__":      # python -m sim.recompute RUN_DIR [RUN_DIR ...]
    dirs = [a for a in sys.argv[1:] if a != "--force"]
    if not dirs:
        sys.exit("usage: python -m sim.recompute [--force] RUN_DIR [RUN_DIR ...]")
    for d in dirs:
        main(d, force="--force" in sys.argv)
    if len(dirs) > 1:
        print(summarize(dirs, pathlib.Path(dirs[0]).parent))
