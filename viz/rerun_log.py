"""Rerun recordings of a run, written headless from the run's plain arrays.

The recording is made *after* the run from the columnar arrays of ``timeseries.npz``
(docs/run_folder.md; keys ``t``, ``wheelset_y``, ``a``, ``fn``, ``xi`` ...), so an
unlogged run pays nothing, and a logged one pays one ``rr.send_columns`` call per entity (no
per-step Python loop for the time series). Contact patches (ellipse, traction vectors,
adhesion/slip map) come from :class:`wheelrail.CreepResult` objects, either the caller's or
recomputed by :func:`compute_patches` from the recorded contact inputs at a rate the caller
chooses.

Entities (timeline ``sim_time``, a duration in simulated seconds)::

    track/rails                       static LineStrips3D, rails at Y = ±l0 (track frame, m)
    vehicle/<body>                    Transform3D per logged step (track frame, m), static shape
    plots/wheelset_y                  Scalars (front, rear), m
    plots/wheelset_yaw                Scalars (front, rear), rad
    plots/carbody_y, plots/carbody_yaw
    contacts/<contact>/creepage       Scalars (xi, eta), -
    contacts/<contact>/spin           Scalars phi, 1/m
    contacts/<contact>/fn             Scalars fn, N
    contacts/<contact>/force          Scalars (fx, fy), N (rail on wheel, contact frame)
    contacts/<contact>/mz             Scalars mz, N m
    contacts/<contact>/semi_axes      Scalars (a, b), m
    contacts/<contact>/geometry       Scalars (gamma rad, rolling radius r m, rail position yr m)
    patches/<contact>/ellipse         LineStrips2D: the Hertz ellipse (mm), every logged step
    patches/<contact>/adhesion        Points2D at element centres (mm): green sticks, red slips
    patches/<contact>/traction        Arrows2D (px, py) at the element centres (scaled, see below)

``<contact>`` is ``<front|rear>_<left|right>_<tread|flange>`` for index [wheelset, side, point]
of the schema (e.g. ``rear_right_tread`` = [1, 1, 0], the study's right rear wheel), and
``<front|rear>_<left|right>_hidden`` (point index 2 here) for the third contact of a wheel that
the table's two slots hide at a branch jump (docs/conventions.md, "Branches"), read from the
schema's ``<field>_hidden`` arrays [t, wheelset, side]. A contact is logged when its ``fn`` is
positive at some logged step (NaN = no contact point); each logs the entities whose fields the
timeseries has (a run without ``a_hidden`` ... gets only the hidden ``fn``, ``force`` and
``geometry`` entities it has fields for).

The 2D patch views draw the rolling direction ``x`` to the right and the lateral ``y`` (left of
``x``, docs/conventions.md) **up**; Rerun's 2D y axis points down, so 2D positions are
``(x, -y)`` in mm. Traction arrows have length ``TRACTION_ARROW_MM`` (mm) per ``mu * p0`` of the
loaded contact with the largest ``mu * p0`` among the logged patches (the scale is written in
``patches/legend``).
"""
from __future__ import annotations

import math
import pathlib
from collections.abc import Mapping, Sequence

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

WHEELSETS = ("front", "rear")
SIDES = ("left", "right")
#: point index 2 is the hidden third contact of a wheel (``<field>_hidden`` arrays)
POINTS = ("tread", "flange", "hidden")
HIDDEN = 2
TIMELINE = "sim_time"
#: Arrow length (mm) of a traction equal to mu * p0 of the most loaded logged patch.
TRACTION_ARROW_MM = 3.0
ADHESION_RGB = (30, 160, 60)
SLIP_RGB = (220, 40, 40)
#: Default shapes, from models/two_axle/params.toml (r0, l0, carbody half_size); override with
#: ``geometry=``.
DEFAULT_GEOMETRY = {"r0": 0.46, "l0": 0.75, "carbody_half_size": (6.0, 1.4, 0.6)}
ELLIPSE_POINTS = 65


def contact_name(w: int, s: int, p: int) -> str:
    """Entity name of contact [wheelset w, side s, point p], e.g. ``rear_right_tread``."""
    return f"{WHEELSETS[w]}_{SIDES[s]}_{POINTS[p]}"


def _time(t):
    return [rr.TimeColumn(TIMELINE, duration=np.asarray(t, dtype=np.float64))]


def _scalars(rec, path, t, values, names):
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    rec.send_columns(path, indexes=_time(t), columns=rr.Scalars.columns(scalars=values))
    rec.log(path, rr.SeriesLines(names=list(names)), static=True)


def _series(ts, key, w, s, p, idx=slice(None)):
    """Samples ``idx`` of field ``key`` of contact [w, s, p] (p = HIDDEN: ``key_hidden``[:, w, s]),
    or None when the timeseries lacks it."""
    if p == HIDDEN:
        k = key + "_hidden"
        return np.asarray(ts[k])[idx, w, s] if k in ts else None
    return np.asarray(ts[key])[idx, w, s, p] if key in ts else None


def _contacts_present(ts, idx):
    """[(w, s, p)] of the contacts with fn > 0 at some step ``idx``, the hidden ones (p = 2)
    after the wheel's two slots."""
    fn = np.asarray(ts["fn"])[idx]
    out = []
    for w in range(fn.shape[1]):
        for s in range(fn.shape[2]):
            for p in (*range(fn.shape[3]), HIDDEN):
                f = _series(ts, "fn", w, s, p, idx)
                if f is not None and np.any(np.isfinite(f) & (f > 0)):
                    out.append((w, s, p))
    return out


def _ellipse_strip(a, b, n=ELLIPSE_POINTS):
    th = np.linspace(0.0, 2.0 * math.pi, n)
    return np.stack([a * np.cos(th), -b * np.sin(th)], axis=1) * 1e3


def _log_track_and_bodies(rec, ts, idx, geometry):
    t = np.asarray(ts["t"])[idx]
    g = dict(DEFAULT_GEOMETRY)
    g.update(geometry or {})
    pos = np.asarray(ts["body_pos"], dtype=np.float64)[idx]
    x_lo = float(np.nanmin(pos[..., 0])) - 10.0 if pos.size else -10.0
    x_hi = float(np.nanmax(pos[..., 0])) + 10.0 if pos.size else 10.0
    l0 = float(g["l0"])
    rec.log("track/rails", rr.LineStrips3D([[[x_lo, +l0, 0.0], [x_hi, +l0, 0.0]],
                                            [[x_lo, -l0, 0.0], [x_hi, -l0, 0.0]]],
                                           colors=[(150, 150, 165)], radii=[0.03]), static=True)
    quat = np.asarray(ts["body_quat"], dtype=np.float64)[idx]
    names = [str(n) for n in np.asarray(ts["body_names"])]
    r0 = float(g["r0"])
    to_y = [math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]   # xyzw: cylinder axis Z -> Y
    for k, name in enumerate(names):
        path = f"vehicle/{name}"
        ok = np.all(np.isfinite(pos[:, k]), axis=1) & np.all(np.isfinite(quat[:, k]), axis=1)
        if not np.any(ok):
            continue
        q = quat[ok, k][:, [1, 2, 3, 0]]                 # (w, x, y, z) -> Rerun's (x, y, z, w)
        rec.send_columns(path, indexes=_time(t[ok]),
                         columns=rr.Transform3D.columns(translation=pos[ok, k], quaternion=q))
        if name.startswith("axle"):
            rec.log(path, rr.Cylinders3D(lengths=[0.14, 0.14, 2 * l0], radii=[r0, r0, 0.08],
                                         centers=[[0, l0, 0], [0, -l0, 0], [0, 0, 0]],
                                         quaternions=[to_y] * 3,
                                         colors=[(90, 90, 100), (90, 90, 100), (130, 130, 140)]),
                    static=True)
            rec.log(path + "/spoke", rr.Boxes3D(half_sizes=[[0.8 * r0, 0.075, 0.03]] * 2,
                                                centers=[[0, l0, 0], [0, -l0, 0]],
                                                colors=[(200, 150, 50)]), static=True)
        elif name.startswith("wheelset"):
            has_axle = any(n.startswith("axle") for n in names)
            if has_axle:
                rec.log(path, rr.Boxes3D(half_sizes=[[0.15, 0.1, 0.15]] * 2,
                                         centers=[[0, 1.0, 0], [0, -1.0, 0]],
                                         colors=[(50, 65, 150)]), static=True)
            else:
                rec.log(path, rr.Cylinders3D(lengths=[0.14, 0.14], radii=[r0, r0],
                                             centers=[[0, l0, 0], [0, -l0, 0]],
                                             quaternions=[to_y] * 2, colors=[(90, 90, 100)]),
                        static=True)
        elif name in ("carbody", "carbody_rear"):
            hx, hy, hz = (float(v) for v in g["carbody_half_size"])
            if "carbody_rear" in names:            # flexible carbody: two halves, hinge at x = 0
                sgn = 1.0 if name == "carbody" else -1.0
                box = rr.Boxes3D(half_sizes=[[0.5 * hx, hy, hz]], centers=[[sgn * 0.5 * hx, 0, 0]],
                                 colors=[(140, 40, 25, 90)])
            else:
                box = rr.Boxes3D(half_sizes=[[hx, hy, hz]], colors=[(140, 40, 25, 90)])
            rec.log(path, box, static=True)
        else:
            rec.log(path, rr.Boxes3D(half_sizes=[[0.05, 0.05, 0.05]], colors=[(40, 40, 40)]),
                    static=True)


def _normalise_patches(patches, n):
    """{contact key: {step: CreepResult}} from the accepted input forms."""
    out = {}
    for key, val in (patches or {}).items():
        key = tuple(int(k) for k in key)
        if len(key) != 3:
            raise ValueError(f"patch key must be (wheelset, side, point), got {key!r}")
        if isinstance(val, Mapping):
            items = {int(k): v for k, v in val.items() if v is not None}
        elif isinstance(val, Sequence):
            items = {i: v for i, v in enumerate(val) if v is not None}
        else:
            raise ValueError(f"patches[{key}] must be a mapping step -> CreepResult or a "
                             f"sequence aligned with t, got {type(val).__name__}")
        bad = [i for i in items if not 0 <= i < n]
        if bad:
            raise ValueError(f"patch step index must be in [0, {n - 1}], got {bad[0]}")
        out[key] = dict(sorted(items.items()))
    return out


def _log_patches(rec, ts, patches):
    t_all = np.asarray(ts["t"])
    ptop = [r.inputs.mu * 1.5 * r.inputs.fn / (math.pi * r.inputs.a * r.inputs.b)
            for steps in patches.values() for r in steps.values() if r.inputs.fn > 0]
    pmax = max(ptop) if ptop else 1.0
    scale = TRACTION_ARROW_MM / pmax                     # mm per Pa
    rec.log("patches/legend", rr.TextDocument(
        f"Traction arrows: {TRACTION_ARROW_MM:g} mm per {pmax / 1e6:.1f} MPa (mu p0 of the most "
        "loaded logged patch). Green: adhesion, red: slip. x (rolling) right, y (lateral, left) "
        "up; mm.", media_type="text/markdown"), static=True)
    for (w, s, p), steps in patches.items():
        base = f"patches/{contact_name(w, s, p)}"
        ks = list(steps)
        pos, col, vec, lens = [], [], [], []
        for k in ks:
            r = steps[k]
            if r.x is None or r.adhesion is None:
                raise ValueError(f"patch of {contact_name(w, s, p)} at step {k} (method "
                                 f"{r.method!r}) has no traction map; use a discretising method")
            loaded = (np.asarray(r.pn) > 0).ravel() if r.pn is not None else \
                np.ones(np.asarray(r.x).size, dtype=bool)
            x = np.asarray(r.x).ravel()[loaded] * 1e3
            y = np.asarray(r.y).ravel()[loaded] * 1e3
            adh = np.asarray(r.adhesion).ravel()[loaded]
            pos.append(np.stack([x, -y], axis=1).astype(np.float32))
            col.append(np.where(adh[:, None], ADHESION_RGB, SLIP_RGB).astype(np.uint8))
            vec.append((np.stack([np.asarray(r.px).ravel()[loaded],
                                  -np.asarray(r.py).ravel()[loaded]], axis=1) * scale)
                       .astype(np.float32))
            lens.append(x.size)
        if not ks:
            continue
        tk = t_all[ks]
        pos = np.concatenate(pos)
        rec.send_columns(base + "/adhesion", indexes=_time(tk),
                         columns=rr.Points2D.columns(positions=pos, colors=np.concatenate(col))
                         .partition(lens))
        rec.log(base + "/adhesion", rr.Points2D.from_fields(radii=[0.12]), static=True)
        rec.send_columns(base + "/traction", indexes=_time(tk),
                         columns=rr.Arrows2D.columns(origins=pos, vectors=np.concatenate(vec))
                         .partition(lens))
        rec.log(base + "/traction", rr.Arrows2D.from_fields(colors=[(20, 20, 20)], radii=[0.04]),
                static=True)


def _blueprint(contacts, patch_contacts):
    ts_views = [rrb.TimeSeriesView(origin="plots/wheelset_y", name="wheelset y (m)"),
                rrb.TimeSeriesView(origin="plots/wheelset_yaw", name="wheelset yaw (rad)")]
    rr_key = (1, 1, 0) if (1, 1, 0) in contacts else (contacts[0] if contacts else None)
    if rr_key is not None:
        c = contact_name(*rr_key)
        wheel = c.rsplit("_", 1)[0]
        fns = [f"/contacts/{contact_name(*k)}/fn" for k in contacts if k[:2] == rr_key[:2]]
        ts_views += [rrb.TimeSeriesView(origin="/contacts", contents=fns,
                                        name=f"{wheel}: fn per contact (N)"),
                     rrb.TimeSeriesView(origin=f"contacts/{c}/force", name=f"{c}: fx, fy (N)"),
                     rrb.TimeSeriesView(origin=f"contacts/{c}/creepage", name=f"{c}: xi, eta"),
                     rrb.TimeSeriesView(origin=f"contacts/{c}/spin", name=f"{c}: phi (1/m)")]
    patch_views = [rrb.Spatial2DView(origin=f"patches/{contact_name(*k)}", name=contact_name(*k))
                   for k in (patch_contacts or contacts)]
    left = rrb.Vertical(rrb.Spatial3DView(origin="/", contents=["track/**", "vehicle/**"],
                                          name="vehicle"),
                        rrb.Tabs(*patch_views) if patch_views else rrb.TextDocumentView(),
                        row_shares=[3, 2])
    return rrb.Blueprint(rrb.Horizontal(left, rrb.Vertical(*ts_views), column_shares=[3, 2]),
                         collapse_panels=True)


def write_recording(path, timeseries: Mapping, *, patches=None, log_every: int = 1,
                    geometry: Mapping | None = None, application_id: str = "wheelrail-dynamics",
                    recording_id: str | None = None, blueprint: bool = True) -> pathlib.Path:
    """Write a Rerun recording ``path`` (``.rrd``) of one run; no viewer is needed.

    ``timeseries``: the arrays of ``timeseries.npz`` (docs/run_folder.md; a loaded ``NpzFile`` or a
    dict). ``body_pos``/``body_quat``/``body_names`` are optional (no 3D vehicle without them).
    ``patches``: optional ``{(wheelset, side, point): {step index: CreepResult}}`` (or a list
    aligned with ``t`` holding ``None`` where there is no patch), e.g. from
    :func:`compute_patches`; logged at their own steps. ``log_every``: log every n-th sample of
    the time series (>= 1). ``geometry``: shapes of the 3D view (keys of
    ``DEFAULT_GEOMETRY``). Returns the path written.
    """
    if int(log_every) != log_every or log_every < 1:
        raise ValueError(f"log_every must be an integer >= 1, got {log_every!r}")
    for k in ("t", "wheelset_y", "wheelset_yaw"):
        if k not in timeseries:
            raise ValueError(f"timeseries lacks {k!r} (docs/run_folder.md)")
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    t_all = np.asarray(timeseries["t"], dtype=np.float64)
    n = t_all.size
    idx = np.arange(0, n, int(log_every))
    idx = idx[np.isfinite(t_all[idx])]
    t = t_all[idx]
    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    rec.save(str(path))
    try:
        _scalars(rec, "plots/wheelset_y", t, np.asarray(timeseries["wheelset_y"])[idx],
                 ["front", "rear"])
        _scalars(rec, "plots/wheelset_yaw", t, np.asarray(timeseries["wheelset_yaw"])[idx],
                 ["front", "rear"])
        for k in ("carbody_y", "carbody_yaw"):
            if k in timeseries and np.any(np.isfinite(np.asarray(timeseries[k]))):
                _scalars(rec, f"plots/{k}", t, np.asarray(timeseries[k])[idx], ["carbody"])
        if all(k in timeseries for k in ("body_pos", "body_quat", "body_names")):
            _log_track_and_bodies(rec, timeseries, idx, geometry)
        contacts = _contacts_present(timeseries, idx) if "fn" in timeseries else []
        fields = {"creepage": (("xi", "eta"), ("xi", "eta")), "spin": (("phi",), ("phi (1/m)",)),
                  "fn": (("fn",), ("fn (N)",)), "force": (("fx", "fy"), ("fx (N)", "fy (N)")),
                  "mz": (("mz",), ("mz (N m)",)), "semi_axes": (("a", "b"), ("a (m)", "b (m)")),
                  "geometry": (("gamma", "r", "yr"), ("gamma (rad)", "r (m)", "yr (m)"))}
        for (w, s, p) in contacts:
            c = contact_name(w, s, p)
            for ent, (keys, names) in fields.items():
                cols = [_series(timeseries, k, w, s, p, idx) for k in keys]
                if all(v is not None for v in cols):
                    _scalars(rec, f"contacts/{c}/{ent}", t, np.stack(cols, 1), names)
            a = _series(timeseries, "a", w, s, p, idx)
            b = _series(timeseries, "b", w, s, p, idx)
            if a is not None and b is not None:
                fn = _series(timeseries, "fn", w, s, p, idx)
                on = np.isfinite(a) & np.isfinite(b) & np.isfinite(fn) & (fn > 0)
                strips = [_ellipse_strip(ai, bi) if o else np.zeros((0, 2))
                          for ai, bi, o in zip(a, b, on)]
                rec.send_columns(f"patches/{c}/ellipse", indexes=_time(t),
                                 columns=rr.LineStrips2D.columns(strips=strips))
                rec.log(f"patches/{c}/ellipse", rr.LineStrips2D.from_fields(
                    colors=[(30, 30, 30)], radii=[0.05]), static=True)
        pnorm = _normalise_patches(patches, n)
        if pnorm:
            _log_patches(rec, timeseries, pnorm)
        if blueprint:
            rec.send_blueprint(_blueprint(contacts, list(pnorm)))
    finally:
        rec.flush()
        rec.disconnect()
    return path


#: creep-force methods whose results carry traction maps (px, py, adhesion)
MAP_METHODS = ("fastsim", "fastsim-elliptic", "fastsim-modified", "exact")


def compute_patches(timeseries: Mapping, *, contacts=None, every: int = 10, method="fastsim",
                    grid=(20, 20), mu=None, **options) -> dict:
    """Traction maps recomputed from the recorded contact inputs, every ``every`` samples.

    Returns ``{(wheelset, side, point): {step: wheelrail.CreepResult}}`` for
    :func:`write_recording`. ``contacts`` defaults to every contact that carries load at one of
    these steps: both slots (tread 0, flange/second point 1) and the hidden third point (2, from
    the ``<field>_hidden`` arrays, when the timeseries has its ``a, b, xi, eta, phi``); ``mu``
    defaults to the recorded ``timeseries["mu"]`` (the hidden point takes its wheel's tread
    slot's, or ``mu_hidden`` if recorded). Steps without load (fn <= 0 or NaN) are skipped.
    ``method`` must give a traction map (:data:`MAP_METHODS`).
    """
    import wheelrail

    if int(every) != every or every < 1:
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    n = np.asarray(timeseries["t"]).size
    steps = np.arange(0, n, int(every))
    fields = ("a", "b", "fn", "xi", "eta", "phi")
    if contacts is None:
        contacts = [c for c in _contacts_present(timeseries, steps)
                    if all(_series(timeseries, k, *c, steps) is not None for k in fields)]
    if mu is None and "mu" not in timeseries:
        raise ValueError("mu not given and timeseries has no 'mu'")
    out = {}
    for key in contacts:
        w, s, p = (int(k) for k in key)
        if not 0 <= p <= HIDDEN:
            raise ValueError(f"contact point index must be 0 (tread), 1 (flange) or 2 (hidden), "
                             f"got {p}")
        arr = [_series(timeseries, k, w, s, p) for k in fields]
        if any(v is None for v in arr):
            miss = [k for k, v in zip(fields, arr) if v is None]
            raise ValueError(f"timeseries lacks {miss} for contact {contact_name(w, s, p)}")
        if mu is None:
            mu_arr = _series(timeseries, "mu", w, s, p)
            if mu_arr is None:                    # hidden point: its wheel's tread slot's mu
                mu_arr = _series(timeseries, "mu", w, s, 0)
        res = {}
        for i in steps:
            v = [float(x[i]) for x in arr]
            m = float(mu) if mu is not None else float(mu_arr[i])
            if not all(math.isfinite(x) for x in v + [m]) or v[2] <= 0:
                continue
            res[int(i)] = wheelrail.creep_forces(*v, mu=m, method=method, grid=grid, **options)
        out[tuple(key)] = res
    return out


def write_run_recording(run_dir, *, path=None, log_every: int = 1, patch_every: int | None = 10,
                        patch_method: str | None = None, patch_grid=None) -> pathlib.Path:
    """``run_dir/recording.rrd`` (or ``path``) from a finished run's ``timeseries.npz``.

    Patches of every loaded contact (both slots and the hidden point) are recomputed every ``patch_every`` samples
    (``None`` or 0: no patches) with the run's own method, grid, flexibility and march from
    ``summary.json`` (``patch_method``/``patch_grid`` override), so the map shown is the one
    behind the force the simulation applied at that step; a method without traction maps
    (``"linear"``, ``"polach"``, ``"fastrip"``, ``"exact-table"``) falls back to ``"fastsim"``'s. Returns the path written.
    """
    from .run_folder import read_run

    run_dir, ts, summary = read_run(run_dir)
    patches = None
    if patch_every:
        if patch_method is not None and patch_method not in MAP_METHODS:
            raise ValueError(f"patch_method must give traction maps, one of {MAP_METHODS}, got "
                             f"{patch_method!r}")
        m = patch_method or summary.get("method") or "fastsim"
        if m not in MAP_METHODS:
            m = "fastsim"
        g = tuple(patch_grid or summary.get("grid") or (20, 20))
        opt = {}
        if m in ("fastsim", "fastsim-elliptic"):
            if summary.get("flexibility"):
                opt["flexibility"] = summary["flexibility"]
            if summary.get("march") not in (None, "projection"):
                opt["march"] = summary["march"]
        patches = compute_patches(ts, every=int(patch_every), method=m, grid=g, **opt)
    return write_recording(path or run_dir / "recording.rrd", ts, patches=patches,
                           log_every=log_every)


if __name__ == "__main__":      # python -m viz.rerun_log RUN_DIR [--log-every N] [--patch-every N] [--out PATH]
    import argparse

    ap = argparse.ArgumentParser(prog="python -m viz.rerun_log",
                                 description="Write RUN_DIR/recording.rrd from a finished run.")
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="recording path (default RUN_DIR/recording.rrd)")
    ap.add_argument("--log-every", type=int, default=1, help="log every n-th sample (default 1)")
    ap.add_argument("--patch-every", type=int, default=10,
                    help="contact patches every n-th sample, 0 = none (default 10)")
    ns = ap.parse_args()
    print(write_run_recording(ns.run_dir, path=ns.out, log_every=ns.log_every,
                              patch_every=ns.patch_every))
