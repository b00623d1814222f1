"""Critical speeds: time-domain bisection on decay, and eigenvalues of the linearised model.

Time domain (``critical_speed``): the criterion is the one of the reference study's stability
test — release the vehicle with the scenario's initial lateral offset on ideal straight track
and call it stable when the lateral wheelset motion decays (growth rate of the half-cycle
peaks < 0, or the final amplitude below half the initial one; :mod:`sim.analysis`). The
critical speed is the bracket [highest stable, lowest unstable] found by bisection to
``tol_kmh``. With dry friction and flange/bump-stop nonlinearities the result depends on the
initial offset (a subcritical limit cycle can coexist with a stable centre); that is why the
offset is part of the scenario.

Linear (``linear_critical_speed``): MuJoCo's finite-difference transition matrix
(``mjd_transitionFD``, centred differences) around the centred steady run at speed V gives
the discrete eigenvalues ``mu``; continuous ones are ``s = log(mu) / dt``. Every root counts
(:func:`classify_roots`): a real one with positive real part is a divergence (static
instability, e.g. negative local conicity about the centred position, as on the worn 0.40
scene), an oscillatory one of a lateral mode is hunting. The linear critical speed is the lowest
speed at which the largest real part of any non-neutral root crosses zero (bisection); when
the system is unstable already at the lowest speed examined the result says so
(``stability.status``) instead of giving a speed. The earlier definition, an oscillatory
eigenvalue of 0.3-15 Hz crosses zero, is ``hunting_critical_speed_kmh``; every mode is
labelled by what moves (:func:`eigen`: wheelsets, carbody lateral, carbody yaw, other), and the
first crossing of each
kind is reported beside it; the modes are also followed across speeds by their lateral shape
(:func:`track_modes`, MAC), with each tracked mode's crossing (``tracked_modes``, and a root-locus
figure). The linearisation needs smooth forces: creep forces from Kalker's
linear theory and no Coulomb friction (MuJoCo's frictionloss is non-smooth), as in every
linear stability analysis; the time-domain counterpart with the same settings (criterion
"lateral": the carbody must settle too) is reported beside it. ``mjd_transitionFD`` does not
support RK4: the linearisation uses semi-implicit Euler with a 0.1 ms step. The columns of the
element build's friction states (MuJoCo activations, whose forces the passive callback forms)
are differences of whole steps (:func:`sim.linearisation.linearise`): ``mjd_transitionFD``
would leave those forces out.
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from . import coupling, runner
from .linearisation import linearise
from .scenario import Scenario


CRITERIA = ("wheelsets", "lateral")
LATERAL_MIN_S = 12.0     # sim.analysis.rms_growth: three full 2-s windows in the second half


def _is_stable(scn: Scenario, v_kmh: float, duration: float, criterion: str = "wheelsets") -> tuple[bool, dict]:
    """One run of the bisection. ``criterion``: "wheelsets" (the study's: the run summary's
    ``stable``, i.e. the lateral wheelset motion decays) or "lateral" (that, and the carbody's
    lateral and yaw motion decays too: windowed-RMS growth rate over the second half of the run
    below zero, :func:`sim.analysis.rms_growth`; the yaw counted as the lateral displacement at
    the axles, yaw times the semi-wheelbase)."""
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
    if criterion == "lateral" and duration < LATERAL_MIN_S:
        raise ValueError(f"criterion 'lateral' needs runs of at least {LATERAL_MIN_S:g} s (three "
                         f"2-s windows in the second half), got duration {duration!r} s")
    s, ser = runner.run(scn.replace(speed_kmh=v_kmh, duration_s=duration).validate(), None, record=False)
    stable = bool(s["stable"])
    if criterion == "lateral":
        from . import analysis
        t = ser["t"]
        a = float(scn.vehicle_params()["wheelset"]["semi_wheelbase"])   # scales y only: slope unchanged
        g_lat = analysis.rms_growth(t, ser["carbody_y"])
        g_yaw = analysis.rms_growth(t, a * ser["carbody_yaw"])
        s["carbody_lateral_growth_rate_per_s"] = g_lat
        s["carbody_yaw_growth_rate_per_s"] = g_yaw
        s["carbody_growth_rate_per_s"] = max(g_lat, g_yaw)
        if s["status"] == "ok":
            if math.isnan(g_lat) or math.isnan(g_yaw):      # -inf (died out) is a verdict
                raise RuntimeError(f"carbody growth rate not measurable at {v_kmh} km/h "
                                   f"(lateral {g_lat}, yaw {g_yaw}): run of {t[-1]:.2f} s")
            if max(g_lat, g_yaw) >= 0.0:
                stable = False
    return stable, s


def ramp_down(scn: Scenario, out_dir=None, *, v_start_kmh: float | None = None, v_end_kmh: float | None = None,
              rate_kmh_per_s: float = 1.0, threshold_m: float = 1.0e-3, chunk_s: float = 0.01,
              progress: bool = False) -> dict:
    """Nonlinear critical speed by a slow speed ramp-down from a hunting state.

    The vehicle starts at ``v_start_kmh`` (default: the scenario's speed, which must hunt) from the
    scenario's offset, hunts for 2 s, then its speed is lowered at ``rate_kmh_per_s``. The speed
    is imposed kinematically (the moving frame's V and the wheels' spin are scaled every
    ``chunk_s``; the frame's deceleration, < 1 % of g, is not applied as a fictitious force).
    The hunting amplitude (max |y| of the wheelsets over each 0.5 s window, after removing its
    mean) is recorded against speed; the critical speed is the speed at which it first falls
    below ``threshold_m`` — the lower end of the limit-cycle branch, i.e. the lowest speed at
    which large-amplitude hunting survives (below the linear critical speed with subcritical
    behaviour).
    """
    import mujoco as mj
    v0 = v_start_kmh or scn.speed_kmh
    v1 = v_end_kmh or scn.v_lo_kmh
    sc = scn.replace(speed_kmh=v0).validate()
    sim = runner.prepare(sc)
    m, d = sim.model, sim.data
    dt = m.opt.timestep
    nstep = max(1, int(round(chunk_s / dt)))
    step_of = scn.step_at          # the scenario's step, scaled down with V (Scenario.step_at)
    spin = [m.jnt_dofadr[j] for j in range(m.njnt) if m.joint(j).name.startswith("spin")]
    V = sc.speed
    t_hunt = 2.0
    rows, ys, ts = [], [], []
    crit = None
    status = "ok"
    with coupling.installed():
        while True:
            mj.mj_step(m, d, nstep=nstep)
            if not np.all(np.isfinite(d.qpos)) or d.warning[mj.mjtWarning.mjWARN_BADQACC].number:
                status = "diverged"
                break
            if d.userdata[coupling.H_STATUS] > 0:
                status = "derailed"          # left the contact table: no result below this
                break
            if coupling.failure(d.userdata) is not None:
                status = "diverged"          # a creep-force solve failed (e.g. exact did not converge)
                break
            if d.time > t_hunt:
                v_new = max(V - rate_kmh_per_s / 3.6 * nstep * dt, v1 / 3.6)
                for sd in spin:
                    d.qvel[sd] *= v_new / V
                d.userdata[coupling.H_V] = v_new
                for w in range(sim.info.n_wheelsets):
                    d.userdata[coupling.WS_BASE + w * coupling.WS_LEN + 3] = v_new / sim.table.r0
                V = v_new
                dt = step_of(3.6 * V)
                m.opt.timestep = dt
                nstep = max(1, int(round(chunk_s / dt)))
            ys.append([d.qpos[sim.ws_qadr[w] + 1] for w in range(sim.info.n_wheelsets)])
            ts.append(d.time)
            if len(ts) * chunk_s >= 0.5:
                y = np.array(ys)
                amp = float(np.max(np.abs(y - y.mean(axis=0))))
                rows.append({"t": ts[-1], "speed_kmh": V * 3.6, "amplitude_m": amp})
                if progress:
                    print(f"  t {ts[-1]:6.2f} s  {V * 3.6:7.2f} km/h  amplitude {amp * 1e3:.3f} mm", flush=True)
                ys, ts = [], []
                if d.time > t_hunt and amp < threshold_m and crit is None:
                    crit = V * 3.6
                    break
            if V * 3.6 <= v1 + 1e-9:
                break
    res = {"scenario": scn.name, "method": scn.method, "wheel_rail": _wheel_rail(scn),
           "params": dict(scn.params), "criterion": (
        f"speed ramp-down at {rate_kmh_per_s} km/h/s from {v0} km/h: hunting amplitude below "
        f"{threshold_m * 1e3:g} mm"), "critical_speed_kmh": crit, "status": status, "envelope": rows}
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "ramp_down.json").write_text(json.dumps(runner._jsonable(res), indent=2) + "\n")
        try:
            from viz.figures import series_grid
            series_grid(None, {"hunting amplitude": ([r["speed_kmh"] for r in rows],
                                                     [1e3 * r["amplitude_m"] for r in rows])},
                        out / "ramp_down.png", xlabel="speed (km/h)", ylabel="amplitude (mm)",
                        title=f"{scn.name}: ramp-down, " + (f"critical {crit:.1f} km/h" if crit is not None
                                                            else "critical speed not reached"),
                        markers=False)
        except Exception:
            pass
    return res


def _wheel_rail(scn: Scenario) -> str:
    """What the wheels run on: "cone" (an exact cone, also the study's 0.05 scene) or
    "profiles" (the study's profile scenes or a contact table): figures keep them apart."""
    if scn.profiles == "cone" or (scn.profiles == "study" and scn.conicity is not None
                                  and abs(scn.conicity - 0.05) < 1e-9):
        return "cone"
    return "profiles"


def bisect_speed(stable_at, lo: float, hi: float, tol: float, *, low: str, high: str) -> dict:
    """Bisection for the speed (km/h) where ``stable_at(v)`` turns False, one crossing assumed:
    ``{"critical_speed_kmh", "bracket_kmh"}``, or ``critical_speed_kmh = None`` with the note
    ``low`` (not stable at ``lo``) or ``high`` (stable at ``hi``)."""
    if not stable_at(lo):
        return {"critical_speed_kmh": None, "note": low}
    if stable_at(hi):
        return {"critical_speed_kmh": None, "note": high}
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if stable_at(mid):
            lo = mid
        else:
            hi = mid
    return {"critical_speed_kmh": 0.5 * (lo + hi), "bracket_kmh": [lo, hi]}


def critical_speed(scn: Scenario, out_dir=None, *, mode: str = "bisection", progress: bool = False,
                   criterion: str = "wheelsets") -> dict:
    """Time-domain critical speed by bisection on decay (see module docstring), or ramp-down.

    ``criterion`` of each run (:func:`_is_stable`): "wheelsets" (default, the study's) or
    "lateral" (the carbody's lateral and yaw motion must decay too).
    """
    if mode == "ramp":
        return ramp_down(scn, out_dir, progress=progress)
    if mode != "bisection":
        raise ValueError(f"mode must be 'bisection' or 'ramp', got {mode!r}")
    lo, hi, tol = scn.v_lo_kmh, scn.v_hi_kmh, scn.tol_kmh
    runs = []
    duration = scn.crit_duration_s
    if criterion == "lateral" and duration < 20.0:
        # the carbody's slow modes need the long runs (Re s of a few 0.01 1/s near the crossing)
        duration = 20.0

    def test(v):
        st, s = _is_stable(scn, v, duration, criterion)
        runs.append({"speed_kmh": v, "stable": st, "growth_rate_per_s": s["growth_rate_per_s"],
                     "carbody_growth_rate_per_s": s.get("carbody_growth_rate_per_s"),
                     "status": s["status"], "frequency_hz": s["frequency_hz"]})
        if progress:
            print(f"  {v:7.2f} km/h: {'stable' if st else 'unstable'} (rate {s['growth_rate_per_s']}, "
                  f"{s['status']})", flush=True)
        return st

    what = ("decay of the lateral wheelset motion from the scenario's initial offset (growth rate < 0)"
            if criterion == "wheelsets" else
            "decay of the lateral wheelset motion from the scenario's initial offset and of the carbody's "
            "lateral and yaw motion (windowed-RMS growth rate over the second half < 0)")
    res = {"scenario": scn.name, "method": scn.method, "wheel_rail": _wheel_rail(scn),
           "criterion": what, "y0_m": scn.y0_m, "duration_s": duration, "params": dict(scn.params),
           "runs": runs}
    res.update(bisect_speed(test, lo, hi, tol, low=f"unstable already at v_lo = {lo} km/h",
                            high=f"stable up to v_hi = {hi} km/h"))
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "critical_speed.json").write_text(json.dumps(runner._jsonable(res), indent=2) + "\n")
    return res


def eigen(scn: Scenario, v_kmh: float, *, settle_s: float = 0.6, eps: float = 1e-6) -> dict:
    """Continuous eigenvalues of the linearised scene at ``v_kmh`` (centred run), and what moves.

    Every mode's composition is measured in one unit, metres of lateral (or longitudinal)
    displacement, from the position part of its eigenvector: the wheelsets' lateral
    displacement y and yaw psi times l0 (the longitudinal motion of the contact points, l0 = half
    their lateral distance), against the carbody's lateral displacement, yaw times the
    semi-wheelbase (its lateral motion over the axles) and roll times 1 m. ``wheelset_share`` =
    wheelsets / (wheelsets + carbody), and ``kind`` names the largest of the three groups
    ("wheelsets", "carbody lateral" = lateral + roll, "carbody yaw"). Modes with little lateral
    content (longitudinal link swing, bounce, pitch: lateral below 10 % of the largest
    longitudinal or vertical displacement in the mode, wheelset roll x l0 and pitch x r0, carbody
    pitch x semi-wheelbase counted as vertical) get share 0 and kind "other". The labels follow
    the eigenvector at each speed, not a tracked mode: where two modes of similar composition
    veer (share near 0.5), a mode's label can change between neighbouring speeds. Link hinge angles are
    left out: their radians are not comparable with metres (the earlier version let them
    dominate the norm and called carbody modes "other").
    """
    A, dt, sim = linearise(scn, v_kmh, settle_s=settle_s, eps=eps)
    m = sim.model
    mu, vec = np.linalg.eig(A)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(mu.astype(complex)) / dt
    a = sim.info.params["wheelset"]["semi_wheelbase"]
    l0 = sim.table.l0
    x = np.abs(vec[:m.nv])
    ws = np.sqrt(sum(x[dd + 1] ** 2 + (l0 * x[dd + 5]) ** 2 for dd in sim.ws_dadr))
    # what is not lateral, in metres too: longitudinal x, vertical z, roll x l0, pitch x r0
    ws_other = np.sqrt(sum(x[dd] ** 2 + x[dd + 2] ** 2 + (l0 * x[dd + 3]) ** 2 + (sim.table.r0 * x[dd + 4]) ** 2
                           for dd in sim.ws_dadr))
    if sim.car_dadr is not None:
        c = sim.car_dadr
        cb_lat = np.sqrt(x[c + 1] ** 2 + x[c + 3] ** 2)
        cb_yaw = a * x[c + 5]
        cb_other = np.sqrt(x[c] ** 2 + x[c + 2] ** 2 + (a * x[c + 4]) ** 2)
    else:
        cb_lat = cb_yaw = cb_other = np.zeros_like(ws)
    cb = np.sqrt(cb_lat ** 2 + cb_yaw ** 2)
    lateral = np.sqrt(ws ** 2 + cb ** 2)
    scale = np.maximum(lateral, np.maximum(ws_other, cb_other))
    has_lat = lateral >= 0.1 * np.maximum(scale, 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(has_lat, ws / (ws + cb), 0.0)
    groups = np.stack([ws, cb_lat, cb_yaw])
    names = np.array(["wheelsets", "carbody lateral", "carbody yaw"])
    kind = np.where(has_lat, names[np.argmax(groups, axis=0)], "other")
    # the lateral mode shape in metres (complex), for following a mode across speeds (MAC)
    v = vec[:m.nv]
    comps = [c for dd in sim.ws_dadr for c in (v[dd + 1], l0 * v[dd + 5])]
    if sim.car_dadr is not None:
        c = sim.car_dadr
        comps += [v[c + 1], v[c + 3], a * v[c + 5]]
    return {"speed_kmh": v_kmh, "s": s, "wheelset_share": np.nan_to_num(share), "kind": kind,
            "shape": np.array(comps), "dt": dt}


def mac(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Modal assurance criterion ``|u_i^H v_j|^2 / (|u_i|^2 |v_j|^2)`` of the columns of two
    complex mode-shape arrays (Allemang & Brown 1982): 1 for the same shape (any complex
    scale), 0 for orthogonal ones."""
    num = np.abs(u.conj().T @ v) ** 2
    den = np.outer(np.sum(np.abs(u) ** 2, axis=0), np.sum(np.abs(v) ** 2, axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / den, 0.0)


def _candidates(e: dict, fmin: float, fmax: float) -> np.ndarray:
    """Indices of the oscillatory lateral modes of an :func:`eigen` result (upper half plane)."""
    s = e["s"]
    f = s.imag / (2 * math.pi)
    return np.flatnonzero(np.isfinite(s) & (f >= fmin) & (f <= fmax) & (e["kind"] != "other"))


def _match(prev_shape: np.ndarray, e: dict, fmin: float, fmax: float, mac_min: float):
    """Best one-to-one match of the columns of ``prev_shape`` among ``e``'s candidate modes
    (maximum total MAC, scipy's linear_sum_assignment); returns per column (index, MAC), index
    -1 where the best MAC is below ``mac_min`` (the mode is lost)."""
    from scipy.optimize import linear_sum_assignment
    cand = _candidates(e, fmin, fmax)
    out = [(-1, 0.0)] * prev_shape.shape[1]
    if cand.size == 0 or prev_shape.shape[1] == 0:
        return out
    M = mac(prev_shape, e["shape"][:, cand])
    rows, cols = linear_sum_assignment(-M)
    for r, c in zip(rows, cols):
        if M[r, c] >= mac_min:
            out[r] = (int(cand[c]), float(M[r, c]))
    return out


def track_modes(scans: list, *, fmin: float = 0.3, fmax: float = 15.0, mac_min: float = 0.6) -> list:
    """Follow each oscillatory lateral mode across speeds by its shape, not its label.

    ``scans``: :func:`eigen` results at increasing speeds. A track starts at every candidate mode
    (0.3-15 Hz, lateral content) of the first scan, and at any mode of a later scan that no track
    reached; from one speed to the next it continues at the mode whose lateral mode shape
    (``eigen``'s ``shape``, metres) matches best, one-to-one, by the MAC (:func:`mac`); a
    track ends where the best MAC falls below ``mac_min``. Returns tracks as dicts of lists
    ``speeds_kmh, re_per_s, freq_hz, kind, wheelset_share, mac`` (``mac``: with the previous
    speed's shape, 1 at the start). Labels (``kind``) are per speed, so a tracked mode whose
    composition veers keeps its track while its label may change.
    """
    tracks = []
    live = []      # (track, index in the last scan)
    for n, e in enumerate(scans):
        taken = set()
        if live:
            prev = np.stack([scans[n - 1]["shape"][:, i] for _, i in live], axis=1)
            nxt = []
            for (tr, _), (j, q) in zip(live, _match(prev, e, fmin, fmax, mac_min)):
                if j >= 0:
                    _append(tr, e, j, q)
                    nxt.append((tr, j))
                    taken.add(j)
            live = nxt
        for j in _candidates(e, fmin, fmax):
            if int(j) not in taken:
                tr = {k: [] for k in ("speeds_kmh", "re_per_s", "freq_hz", "kind", "wheelset_share", "mac")}
                _append(tr, e, int(j), 1.0)
                tracks.append(tr)
                live.append((tr, int(j)))
    return tracks


def _append(tr: dict, e: dict, j: int, q: float) -> None:
    tr["speeds_kmh"].append(float(e["speed_kmh"]))
    tr["re_per_s"].append(float(e["s"][j].real))
    tr["freq_hz"].append(float(e["s"][j].imag / (2 * math.pi)))
    tr["kind"].append(str(e["kind"][j]))
    tr["wheelset_share"].append(float(e["wheelset_share"][j]))
    tr["mac"].append(float(q))


def least_damped(s: np.ndarray, kind: np.ndarray | None = None, want: str | None = None,
                 fmin: float = 0.3, fmax: float = 15.0) -> int:
    """Index of the least damped oscillatory eigenvalue (fmin..fmax Hz), of kind ``want`` if
    given (``kind`` from :func:`eigen`); -1 if there is none."""
    f = np.abs(s.imag) / (2 * math.pi)
    sel = (f >= fmin) & (f <= fmax) & np.isfinite(s)
    if kind is not None and want is not None:
        sel &= kind == want
    if not np.any(sel):
        return -1
    idx = np.flatnonzero(sel)
    return int(idx[np.argmax(s.real[idx])])


RE_NEUTRAL = 5.0e-3    # 1/s: band of the neutral (rigid-body) real roots, see classify_roots
F_REAL = 0.01          # Hz: below this a root counts as real (non-oscillatory)
INSTABILITIES = ("divergence", "hunting", "flutter", "numerical")


def classify_roots(e: dict, *, re_tol: float = RE_NEUTRAL) -> dict:
    """What every continuous root of an :func:`eigen` result is, whatever its frequency.

    Per root (arrays over ``e["s"]``): ``neutral`` (``|Re s| < re_tol`` and ``f < F_REAL``: the
    rigid-body coordinates whose stiffness is zero, e.g. the wheels' spin angles and the run's
    longitudinal position, whose zero roots the finite differences move by up to 1.4e-3 1/s on
    the two-axle scenes, 10-250 km/h; a real divergence slower than ``re_tol``, time constant
    above 200 s, is not told apart from them), and
    ``instability``, the name a railway engineer uses for an unstable root of that shape:

    - "divergence": a real root (``f < F_REAL``), static instability. A wheelset on a profile pair
      whose local conicity about the linearisation point is negative has one: its kinematic
      equations ``y' = V psi``, ``psi' = -V lambda y / (r0 l0)`` give ``y'' = -(V^2 lambda / (r0 l0)) y``,
      i.e. ``s = +-V sqrt(-lambda / (r0 l0))``, real, one positive, for ``lambda < 0``.
    - "hunting": an oscillatory root of a mode with lateral content (``kind`` not "other"):
      flutter of the lateral dynamics (kinematic or body hunting).
    - "flutter": an oscillatory root of a mode without lateral content.
    - "numerical": a root at the Nyquist frequency of the linearisation step (``mu < 0``), an
      artefact of the discrete map.

    ``unstable`` = not neutral and ``Re s > 0``. Complex roots come in conjugate pairs:
    only the upper half plane (``Im s >= 0``) is kept in ``upper``.
    """
    s = np.asarray(e["s"])
    f = np.abs(s.imag) / (2 * math.pi)
    fin = np.isfinite(s)
    neutral = fin & (np.abs(s.real) < re_tol) & (f < F_REAL)
    real = f < F_REAL
    dt = e.get("dt")
    nyq = (f > 0.45 / dt) if dt else np.zeros(s.shape, bool)
    lateral = np.asarray(e["kind"]) != "other"
    inst = np.where(real, "divergence", np.where(nyq, "numerical", np.where(lateral, "hunting", "flutter")))
    return {"neutral": neutral, "instability": inst, "freq_hz": f, "upper": fin & (s.imag >= 0),
            "unstable": fin & ~neutral & (s.real > 0.0)}


def _root(e: dict, c: dict, j: int) -> dict:
    return {"re_per_s": float(e["s"][j].real), "freq_hz": float(c["freq_hz"][j]),
            "instability": str(c["instability"][j]), "kind": str(e["kind"][j]),
            "wheelset_share": float(e["wheelset_share"][j])}


def unstable_roots(e: dict, *, re_tol: float = RE_NEUTRAL) -> list:
    """Every root of an :func:`eigen` result with ``Re s > 0`` that is not neutral, real or
    oscillatory at any frequency, largest real part first, one per conjugate pair: dicts
    ``re_per_s, freq_hz, instability`` ("divergence", "hunting", ..., :func:`classify_roots`)
    ``, kind, wheelset_share``."""
    c = classify_roots(e, re_tol=re_tol)
    idx = np.flatnonzero(c["unstable"] & c["upper"])
    return [_root(e, c, int(j)) for j in idx[np.argsort(-e["s"].real[idx])]]


def _describe(r: dict) -> str:
    """One root of :func:`unstable_roots` in words, e.g. "divergence +6.920 1/s (wheelsets)"."""
    at = "" if r["instability"] == "divergence" else f" at {r['freq_hz']:.3f} Hz"
    return f"{r['instability']} {r['re_per_s']:+.3f} 1/s{at} ({r['kind']})"


def max_root(e: dict, *, re_tol: float = RE_NEUTRAL) -> int:
    """Index of the root with the largest real part among all non-neutral roots (any
    frequency, real or complex; :func:`classify_roots`), leaving out the "numerical" ones at
    the linearisation step's Nyquist frequency (an unstable one would be the discrete step's,
    not the vehicle's); -1 if there is none."""
    c = classify_roots(e, re_tol=re_tol)
    idx = np.flatnonzero(np.isfinite(e["s"]) & ~c["neutral"] & (c["instability"] != "numerical"))
    if idx.size == 0:
        return -1
    return int(idx[np.argmax(e["s"].real[idx])])


def _real_roots(e: dict, *, re_tol: float = RE_NEUTRAL, re_min: float = -1.0, n: int = 4) -> list:
    """Up to ``n`` largest non-neutral real roots above ``re_min`` (1/s), largest first."""
    c = classify_roots(e, re_tol=re_tol)
    sel = np.flatnonzero(np.isfinite(e["s"]) & ~c["neutral"] & (c["freq_hz"] < F_REAL)
                         & c["upper"] & (e["s"].real > re_min))
    return sorted((float(e["s"][j].real) for j in sel), reverse=True)[:n]


def linear_scene(scn: Scenario) -> Scenario:
    """The smooth version of a scene that the linearisation needs (module docstring)."""
    # mjd_transitionFD supports the Euler-type integrators only (not RK4): semi-implicit Euler
    # with a small step, whose discrete map is exp(s dt) + O(dt^2) for the slow modes. The
    # element build's friction elements are linear in stick (slope k1 + k2), where a centred run
    # sits: kept; MuJoCo's frictionloss (the link build) is not smooth: off.
    el = scn.options.suspension == "elements"
    return scn.replace(method="linear", exact_ftol=None, link_friction=el and scn.options.link_friction,
                       spring_friction=el and scn.options.spring_friction,
                       integrator="Euler", timestep=1e-4).validate()


KINDS = ("carbody lateral", "carbody yaw", "wheelsets")


def _verdict(grid, rows, crossing):
    """``(unstable_at, ranges, kinds, crit, status, note)`` of a linear speed scan: per speed
    whether any non-neutral root has Re s >= 0, the unstable speed ranges and root types, the
    critical speed (``crossing("re_max")``, only when stable at the lowest speed) and the
    status in words (:func:`linear_critical_speed`)."""
    unstable_at = [r["re_max"] >= 0 for r in rows]      # nan (no root at all) reads as stable
    ranges = []
    for v, u in zip(grid, unstable_at):
        if u and ranges and ranges[-1][1] == prev:
            ranges[-1][1] = v
        elif u:
            ranges.append([v, v])
        prev = v
    kinds_unstable = sorted({r["instability"] for row in rows for r in row["unstable_roots"]})
    span = f"{grid[0]:g}-{grid[-1]:g} km/h"
    crit = None
    if all(unstable_at):
        status = "unstable at every speed examined"
        note = (f"linearised system unstable at every speed examined ({span}): "
                f"{', '.join(kinds_unstable)}; no critical speed (not 'stable')")
    elif unstable_at[0]:
        status = "unstable at the lowest speed examined"
        note = (f"linearised system unstable at the lowest speed examined ({grid[0]:g} km/h): "
                f"{', '.join(kinds_unstable)}; unstable in {ranges} km/h; no critical speed")
    elif not any(unstable_at):
        status = "stable at every speed examined"
        note = f"linearised system stable at every speed examined ({span})"
    else:
        crit = crossing("re_max")
        status = "critical speed"
        note = (f"linearised system stable below {crit:.1f} km/h; unstable in {ranges} km/h ({span} examined)"
                if crit is not None else f"linearised system unstable in {ranges} km/h ({span} examined)")
    return unstable_at, ranges, kinds_unstable, crit, status, note


def linear_critical_speed(scn: Scenario, out_dir=None, *, progress: bool = False,
                          v_grid_kmh=None, tol_kmh: float = 1.0, time_domain: bool = True,
                          td_duration_s: float = 20.0) -> dict:
    """Linear stability over a speed grid: every root with a positive real part, and the speeds
    at which the linearised system loses stability.

    At each speed every root of the linearised scene is classified (:func:`classify_roots`):
    neutral (rigid-body), or stable/unstable, and an unstable one is a "divergence" (real root:
    static instability, e.g. negative local conicity about the centred position) or "hunting"
    (oscillatory, lateral mode: flutter), etc. ``linear_critical_speed_kmh`` is the lowest speed
    at which the largest real part of any non-neutral root crosses zero (bisection to
    ``tol_kmh``), provided the system is stable at the lowest speed examined; ``stability``
    says in words which case it is ("critical speed", "unstable at every speed examined",
    "unstable at the lowest speed examined", "stable at every speed examined"), with the speed
    ranges where it is unstable and the kinds of unstable roots, so that a missing critical
    speed never reads as "stable". ``hunting_critical_speed_kmh`` is the narrower
    definition (an oscillatory root of 0.3-15 Hz crosses zero), ``divergence_speed_kmh`` the
    zero crossing of the largest real root; the first crossing of each kind of oscillatory mode
    (:func:`eigen`) and the tracked oscillatory modes (:func:`track_modes`) are reported too.

    ``time_domain``: the same smooth scene integrated in time (the scenario's integrator and
    step), bisection with the "lateral" criterion (:func:`_is_stable`: the carbody must settle
    too, since the first mode to go unstable without friction is a carbody mode) over
    ``td_duration_s`` (long enough that the second-half fit sees the slowest mode: its real part
    is within a few 0.01 1/s of zero near the crossing).
    """
    if not (tol_kmh > 0.0):
        raise ValueError(f"tol_kmh must be > 0 km/h, got {tol_kmh!r}")
    lin = linear_scene(scn)
    grid = sorted(float(v) for v in (np.arange(10.0, scn.v_hi_kmh + 1e-9, 10.0) if v_grid_kmh is None
                                     else v_grid_kmh))
    if not grid or not all(math.isfinite(v) and v > 0.0 for v in grid):
        raise ValueError(f"v_grid_kmh must be a non-empty list of speeds > 0 km/h, got {v_grid_kmh!r}")
    table = []
    memo = {}
    eig = {}

    def eigen_at(v):
        if float(v) not in eig:
            eig[float(v)] = eigen(lin, v)
        return eig[float(v)]

    def re_at(v):
        if float(v) in memo:
            return memo[float(v)]
        e = eigen_at(v)

        def mode(i):
            ok = i >= 0
            return (float(e["s"][i].real) if ok else math.nan,
                    abs(float(e["s"][i].imag)) / (2 * math.pi) if ok else math.nan)

        ia = least_damped(e["s"])
        re_a, f_a = mode(ia)
        row = {"speed_kmh": float(v), "re": re_a, "freq_hz": f_a,
               "kind": str(e["kind"][ia]) if ia >= 0 else "",
               "wheelset_share": float(e["wheelset_share"][ia]) if ia >= 0 else math.nan}
        for kd in KINDS:
            row[f"re_{kd}"], row[f"freq_hz_{kd}"] = mode(least_damped(e["s"], e["kind"], kd))
        im = max_root(e)
        top = _root(e, classify_roots(e), im) if im >= 0 else None
        row["max_root"] = top
        row["re_max"] = top["re_per_s"] if top else math.nan
        real = _real_roots(e)
        row["real_roots_per_s"] = real
        row["re_divergence"] = real[0] if real else math.nan
        row["unstable_roots"] = unstable_roots(e)
        table.append(row)
        memo[float(v)] = row
        if progress:
            line = (f"  {v:7.2f} km/h: least damped oscillatory {re_a:+.4f} 1/s at {f_a:.3f} Hz "
                    f"({row['kind']})")
            un = row["unstable_roots"]
            if un:
                line += (f"; UNSTABLE, {len(un)} root{'s' if len(un) > 1 else ''} Re s > 0: "
                         + ", ".join(_describe(r) for r in un[:3]) + (" ..." if len(un) > 3 else ""))
            print(line, flush=True)
        return row

    rows = [re_at(v) for v in grid]

    def crossing(key):
        vals = [r[key] for r in rows]
        for (v0, r0), (v1, r1) in zip(zip(grid, vals), zip(grid[1:], vals[1:])):
            if r0 < 0 <= r1:
                lo, hi = v0, v1
                while hi - lo > tol_kmh:
                    mid = 0.5 * (lo + hi)
                    if re_at(mid)[key] < 0:
                        lo = mid
                    else:
                        hi = mid
                return 0.5 * (lo + hi)
        return None

    unstable_at, ranges, kinds_unstable, crit, status, note = _verdict(grid, rows, crossing)
    if crit is not None:
        first = min((r for r in table if r["re_max"] >= 0 and r["speed_kmh"] >= crit - tol_kmh),
                    key=lambda r: r["speed_kmh"], default=None)
    else:
        first = rows[0] if unstable_at[0] else None
    per_kind = {kd: crossing(f"re_{kd}") for kd in KINDS}
    hunting = crossing("re")
    divergence = crossing("re_divergence")
    speeds = _tracking_speeds(grid, eigen_at, tol_kmh)
    tracked = _tracked_crossings(track_modes([eigen_at(v) for v in speeds]), eigen_at, tol_kmh)
    res = {"scenario": scn.name, "params": dict(scn.params),
           "method": "linear (Kalker), no Coulomb friction",
           "linear_critical_speed_kmh": crit,
           "stability": {"status": status, "speeds_examined_kmh": [grid[0], grid[-1]],
                         "unstable_ranges_kmh": ranges, "unstable_root_types": kinds_unstable,
                         "note": note},
           "definition": "lowest speed at which the largest real part of any non-neutral root (real: "
                         "divergence, or oscillatory at any frequency: hunting/flutter) crosses zero, "
                         "the system being stable at the lowest speed examined",
           "hunting_critical_speed_kmh": hunting,
           "hunting_definition": "lowest speed at which the real part of an oscillatory eigenvalue "
                                 "(0.3-15 Hz) crosses zero",
           "divergence_speed_kmh": divergence,
           "first_unstable_mode": ({"speed_kmh": first["speed_kmh"], **first["max_root"]} if first else None),
           "first_crossing_by_kind_kmh": per_kind,
           "tracked_modes": tracked,
           "eigen_scan": sorted(table, key=lambda r: r["speed_kmh"])}
    if progress:
        print(f"  {note}", flush=True)
    if time_domain:
        # the same smooth scene integrated in time (RK4, the scenario's step): bisection on decay
        # released from a small offset (0.3 mm): the linearisation is about small amplitude, and
        # from 3 mm the growing carbody mode reaches the axle-guard stops (+-20 mm) within 20 s
        smooth = scn.replace(method="linear", exact_ftol=None, link_friction=lin.options.link_friction,
                             spring_friction=lin.options.spring_friction,
                             y0_m=math.copysign(min(abs(scn.y0_m), 3e-4), scn.y0_m or 1.0)).validate()
        lo = max(5.0, 0.8 * crit) if crit else scn.v_lo_kmh     # creep forces get stiff ~ 1/V
        hi = min(scn.v_hi_kmh, 1.25 * crit) if crit else scn.v_hi_kmh
        td = critical_speed(smooth.replace(v_lo_kmh=lo, v_hi_kmh=hi, tol_kmh=tol_kmh,
                                           crit_duration_s=max(scn.crit_duration_s, td_duration_s)), None,
                            progress=progress, criterion="lateral")
        res["time_domain_smooth"] = td
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "linear_critical_speed.json").write_text(json.dumps(runner._jsonable(res), indent=2) + "\n")
        _root_locus(tracked, res["eigen_scan"], out / "root_locus.png", scn.name)
    return res


def _tracking_speeds(grid: list, eigen_at, min_step: float, mac_ok: float = 0.9) -> list:
    """The scan speeds for :func:`track_modes`: the grid, halved where a lightly damped mode
    (Re s > -1 1/s) changes shape fast (its best MAC with the next speed's modes below
    ``mac_ok``, as where two modes veer), down to steps of ``min_step``."""
    speeds = sorted(float(v) for v in grid)
    while True:
        new = []
        for v0, v1 in zip(speeds, speeds[1:]):
            if v1 - v0 <= min_step:
                continue
            e0, e1 = eigen_at(v0), eigen_at(v1)
            c0 = [j for j in _candidates(e0, 0.3, 15.0) if e0["s"][j].real > -1.0]
            if c0 and min(q for _, q in _match(e0["shape"][:, c0], e1, 0.3, 15.0, 0.0)) < mac_ok:
                new.append(0.5 * (v0 + v1))
        if not new:
            return speeds
        speeds = sorted(speeds + new)


def _tracked_crossings(tracks: list, eigen_at, tol_kmh: float) -> list:
    """Per tracked mode (:func:`track_modes` on the scan speeds: the grid refined by
    :func:`_tracking_speeds`) its first zero crossing of Re s, refined by bisection: at each
    midpoint the mode is the one matching (MAC) the shape at the lower end of the bracket.
    Keeps the tracks that span two or more scan speeds; a track's later crossings (back to
    stable and again) are in its ``re_per_s`` list, not in ``crossing``."""
    out = []
    for tr in tracks:
        v = tr["speeds_kmh"]
        if len(v) < 2:
            continue
        cross = None
        for n in range(len(v) - 1):
            if tr["re_per_s"][n] < 0 <= tr["re_per_s"][n + 1]:
                lo, hi = v[n], v[n + 1]
                e_lo = eigen_at(lo)
                j_lo = int(np.argmin(np.abs(e_lo["s"] - complex(tr["re_per_s"][n],
                                                               2 * math.pi * tr["freq_hz"][n]))))
                shape = e_lo["shape"][:, [j_lo]]
                ok = True
                at_hi = (tr["freq_hz"][n + 1], tr["kind"][n + 1], tr["wheelset_share"][n + 1])
                while hi - lo > tol_kmh:
                    mid = 0.5 * (lo + hi)
                    e = eigen_at(mid)
                    j, q = _match(shape, e, 0.3, 15.0, 0.6)[0]
                    if j < 0:
                        ok = False        # lost inside the bracket: keep the bracket so far
                        break
                    if e["s"][j].real < 0:
                        lo, shape = mid, e["shape"][:, [j]]
                    else:
                        hi = mid
                        at_hi = (float(e["s"][j].imag / (2 * math.pi)), str(e["kind"][j]),
                                 float(e["wheelset_share"][j]))
                # the mode at the first unstable speed of the bracket
                cross = {"speed_kmh": 0.5 * (lo + hi), "bracket_kmh": [lo, hi], "refined": ok,
                         "freq_hz": at_hi[0], "kind": at_hi[1], "wheelset_share": at_hi[2]}
                break
        out.append({**tr, "crossing": cross,
                    "label": (f"mode {len(out) + 1}: {tr['freq_hz'][0]:.2f} Hz at {v[0]:g} km/h "
                              f"({tr['kind'][0]})")})
    return out


def _locus_ylim(curves: dict, floor: float = 1.5, margin: float = 0.08) -> tuple:
    """y range of the root locus: at least -floor ... floor (the region of the hunting
    crossings), widened to include every plotted root above it (an unstable root must never be
    clipped off the figure: the cone 0.4's +15.5 1/s at 250 km/h, the worn profile's
    divergence)."""
    top = max((max(y) for _, y in curves.values() if len(y)), default=0.0)
    hi = max(floor, top + margin * max(top, floor))
    return (-floor, hi)


def _root_locus(tracked: list, scan: list, path, name: str) -> None:
    """Re s against speed of the tracked oscillatory modes that come within 1 1/s of zero and of
    the largest non-neutral real roots (divergence branches, by rank at each speed) above
    -1 1/s; y axis from -1.5 1/s up to above the largest plotted root (:func:`_locus_ylim`), and
    the same clipped to -1.5 ... 1.5 1/s (the crossings) in ``<stem>_zoom.png``."""
    from viz import figures
    curves = {tr["label"]: (tr["speeds_kmh"], tr["re_per_s"]) for tr in tracked
              if max(tr["re_per_s"]) > -1.0}
    scan = sorted(scan, key=lambda r: r["speed_kmh"])
    for k in range(2):
        pts = [(r["speed_kmh"], r["real_roots_per_s"][k]) for r in scan if len(r["real_roots_per_s"]) > k]
        if pts and max(p[1] for p in pts) > -1.0:
            curves[f"real root {k + 1} (divergence if > 0)"] = ([p[0] for p in pts], [p[1] for p in pts])
    if curves:
        path = pathlib.Path(path)
        figures.series_grid(None, curves, path, xlabel="speed (km/h)", ylabel="Re s (1/s)",
                            title=f"{name}: tracked lateral modes (MAC) and real roots, linear scene",
                            ylim=_locus_ylim(curves))
        # the same curves clipped to the region of the hunting crossings, beside it
        figures.series_grid(None, curves, path.with_name(path.stem + "_zoom" + path.suffix),
                            xlabel="speed (km/h)", ylabel="Re s (1/s)",
                            title=f"{name}: as {path.name}, clipped to -1.5 ... 1.5 1/s", ylim=(-1.5, 1.5))
