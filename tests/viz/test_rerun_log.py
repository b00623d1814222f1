"""Rerun recordings read back with ``rerun.chunk.RrdReader``: entities, shapes, values, and the
adhesion/slip map against the solver's own result for the same step."""
from __future__ import annotations

import math
import pathlib

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk as rc

import wheelrail
from viz import rerun_log
from wheelrail import hertz

V = 25.0            # 90 km/h, the reference study's speed (sec. 4)
R0, L0 = 0.46, 0.75


def synthetic_timeseries(n=40, dt=0.005, conicity=0.4, mu=0.3):
    """A docs/run_folder.md timeseries of a kinematic hunting cycle: Klingel's wavelength (eq. 12),
    3 mm amplitude, tread contacts of a 0.46 m wheel on a 0.3 m rail head under ~50 kN (Hertz),
    creepages of the order of 1e-3 and spin up to ~1 1/m; flange points unloaded."""
    t = np.arange(n) * dt
    w = 2 * math.pi * V / (2 * math.pi * math.sqrt(R0 * L0 / conicity))
    y0 = 3e-3
    ts = {"t": t, "V": np.full(n, V)}
    ts["wheelset_y"] = np.stack([y0 * np.cos(w * t), y0 * np.cos(w * t - 0.4)], 1)
    ts["wheelset_yaw"] = np.stack([-y0 * w / V * np.sin(w * t), -y0 * w / V * np.sin(w * t - 0.4)], 1)
    ts["carbody_y"] = 0.5 * y0 * np.cos(w * t - 0.2)
    ts["carbody_yaw"] = np.zeros(n)
    shp = (n, 2, 2, 2)
    h = hertz.hertz_contact(1.0 / (2 * R0), 1.0 / (2 * 0.3), 5e4)
    fn = np.zeros(shp)
    a = np.full(shp, np.nan)
    b = np.full(shp, np.nan)
    xi, eta, phi = np.zeros(shp), np.zeros(shp), np.zeros(shp)
    for ws in range(2):
        for s, sg in ((0, 1.0), (1, -1.0)):
            ph = w * t - 0.4 * ws
            f = 5e4 * (1 + 0.1 * sg * np.sin(ph))
            fn[:, ws, s, 0] = f
            a[:, ws, s, 0] = h.a * (f / 5e4) ** (1 / 3)
            b[:, ws, s, 0] = h.b * (f / 5e4) ** (1 / 3)
            xi[:, ws, s, 0] = sg * conicity * ts["wheelset_y"][:, ws] / R0
            eta[:, ws, s, 0] = 2e-3 * np.sin(ph)
            phi[:, ws, s, 0] = -sg * (0.1 + 2.0 * conicity * np.cos(ph))
    ts.update(a=a, b=b, fn=fn, xi=xi, eta=eta, phi=phi, mu=np.full(shp, mu))
    ts.update(fx=-1e3 * xi, fy=-1e3 * eta, mz=np.zeros(shp))
    names = np.array(["wheelset0", "axle0", "wheelset1", "axle1", "carbody"])
    pos = np.zeros((n, 5, 3))
    pos[:, :, 0] = V * t[:, None] + np.array([3.0, 3.0, -3.0, -3.0, 0.0])
    pos[:, :, 1] = np.stack([ts["wheelset_y"][:, 0]] * 2 + [ts["wheelset_y"][:, 1]] * 2
                            + [ts["carbody_y"]], 1)
    pos[:, :, 2] = [R0, R0, R0, R0, 1.5]
    quat = np.zeros((n, 5, 4))
    quat[..., 0] = np.cos(0.5 * ts["wheelset_yaw"][:, [0, 0, 1, 1, 0]])
    quat[..., 3] = np.sin(0.5 * ts["wheelset_yaw"][:, [0, 0, 1, 1, 0]])
    ts.update(body_names=names, body_pos=pos, body_quat=quat)
    return ts


def read_back(path):
    """{entity: {component: [(time_s or None, value), ...]}} of the recording store."""
    out: dict = {}
    for ch in rc.RrdReader(path).stream():
        rb = ch.to_record_batch()
        ent = rb.schema.metadata[b"rerun:entity_path"].decode()
        names = rb.schema.names
        tcol = (rb.column(names.index("sim_time")).cast(pa.int64()).to_numpy() * 1e-9
                if "sim_time" in names else [None] * rb.num_rows)
        for nm in names:
            if ":" not in nm or nm == "sim_time":
                continue
            vals = rb.column(names.index(nm)).to_pylist()
            out.setdefault(ent, {}).setdefault(nm, []).extend(zip(tcol, vals))
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    ts = synthetic_timeseries()
    patches = rerun_log.compute_patches(ts, every=13, grid=(16, 16))
    path = rerun_log.write_recording(tmp_path_factory.mktemp("rrd") / "recording.rrd", ts,
                                     patches=patches, log_every=3)
    return ts, patches, read_back(path), path


def test_entities_and_time_series(recording):
    ts, _, rec, path = recording
    n_log = len(range(0, len(ts["t"]), 3))
    for e in ("/plots/wheelset_y", "/plots/wheelset_yaw", "/track/rails", "/vehicle/carbody",
              "/vehicle/axle1", "/patches/legend"):
        assert e in rec, e
    tread = [f"{ws}_{s}_tread" for ws in ("front", "rear") for s in ("left", "right")]
    for c in tread:
        for sub in ("creepage", "spin", "fn", "force", "mz", "semi_axes"):
            assert f"/contacts/{c}/{sub}" in rec
        for sub in ("ellipse", "adhesion", "traction"):
            assert f"/patches/{c}/{sub}" in rec
    # unloaded flange points are not logged
    assert not any("flange" in e for e in rec)
    rows = rec["/plots/wheelset_y"]["Scalars:scalars"]
    assert len(rows) == n_log
    t = np.array([r[0] for r in rows])
    np.testing.assert_allclose(t, ts["t"][::3], atol=1e-9)
    np.testing.assert_array_equal(np.array([r[1] for r in rows]), ts["wheelset_y"][::3])
    # right rear wheel: creepage (xi, eta) and forces (fx, fy) as recorded, per logged step
    cr = np.array([r[1] for r in rec["/contacts/rear_right_tread/creepage"]["Scalars:scalars"]])
    assert cr.shape == (n_log, 2)
    np.testing.assert_array_equal(cr[:, 0], ts["xi"][::3, 1, 1, 0])
    np.testing.assert_array_equal(cr[:, 1], ts["eta"][::3, 1, 1, 0])
    f = np.array([r[1] for r in rec["/contacts/rear_right_tread/force"]["Scalars:scalars"]])
    np.testing.assert_array_equal(f[:, 1], ts["fy"][::3, 1, 1, 0])
    # bodies move along the track: translation = body_pos (float32 in Rerun)
    tr = np.array([r[1][0] for r in rec["/vehicle/carbody"]["Transform3D:translation"]])
    np.testing.assert_allclose(tr, ts["body_pos"][::3, 4], rtol=1e-6, atol=1e-6)
    q = np.array([r[1][0] for r in rec["/vehicle/axle1"]["Transform3D:quaternion"]])
    np.testing.assert_allclose(q, ts["body_quat"][::3, 3][:, [1, 2, 3, 0]], atol=1e-6)
    # ellipse outline: semi-axes a, -b in mm; both extremes are vertices of the polyline
    # (angles 0 and pi/2 are samples of the 65-point outline), so equal to float32 rounding
    strip = np.array(rec["/patches/rear_right_tread/ellipse"]["LineStrips2D:strips"][1][1][0])
    np.testing.assert_allclose(strip[:, 0].max(), ts["a"][3, 1, 1, 0] * 1e3, rtol=1e-5)
    np.testing.assert_allclose(-strip[:, 1].min(), ts["b"][3, 1, 1, 0] * 1e3, rtol=1e-5)
    # a blueprint store exists, so the file opens in the intended layout
    assert rc.RrdReader(path).blueprints()


def test_adhesion_map_matches_solver(recording):
    """The logged map at one step equals FASTSIM's own result recomputed for that step's
    recorded inputs: element positions, adhesion flags (hence slip fraction) and traction."""
    ts, patches, rec, _ = recording
    k = 26                                   # a patch step (every=13)
    key = (1, 1, 0)
    inputs = [float(ts[f][k, 1, 1, 0]) for f in ("a", "b", "fn", "xi", "eta", "phi")]
    r = wheelrail.creep_forces(*inputs, mu=0.3, method="fastsim", grid=(16, 16))
    assert patches[key][k].fx == r.fx
    rows = rec["/patches/rear_right_tread/adhesion"]
    times = [row[0] for row in rows["Points2D:positions"]]
    i = int(np.argmin(np.abs(np.array(times) - ts["t"][k])))
    assert abs(times[i] - ts["t"][k]) < 1e-9
    pos = np.array(rows["Points2D:positions"][i][1])
    col = np.array(rows["Points2D:colors"][i][1], dtype=np.uint32)
    loaded = r.pn.ravel() > 0
    assert pos.shape == (int(loaded.sum()), 2)
    np.testing.assert_allclose(pos[:, 0], r.x.ravel()[loaded] * 1e3, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(pos[:, 1], -r.y.ravel()[loaded] * 1e3, rtol=1e-6, atol=1e-6)
    green = (col >> 16 & 0xFF) == rerun_log.ADHESION_RGB[1]      # packed 0xRRGGBBAA
    np.testing.assert_array_equal(green, r.adhesion.ravel()[loaded])
    assert 0.0 < 1.0 - green.mean() < 1.0                        # both zones present here
    assert 1.0 - green.mean() == pytest.approx(r.slip_fraction)
    vec = np.array(rec["/patches/rear_right_tread/traction"]["Arrows2D:vectors"][i][1])
    p = np.stack([r.px.ravel()[loaded], -r.py.ravel()[loaded]], 1)
    # same direction and a common positive scale for every element
    scale = np.sum(vec * p) / np.sum(p * p)
    assert scale > 0
    np.testing.assert_allclose(vec, scale * p, rtol=1e-5, atol=1e-6 * np.abs(vec).max())


def test_bad_arguments(tmp_path):
    ts = synthetic_timeseries(n=5)
    with pytest.raises(ValueError, match="log_every"):
        rerun_log.write_recording(tmp_path / "x.rrd", ts, log_every=0)
    with pytest.raises(ValueError, match="wheelset_y"):
        rerun_log.write_recording(tmp_path / "x.rrd", {"t": ts["t"]})
    with pytest.raises(ValueError, match="step index"):
        rerun_log.write_recording(tmp_path / "x.rrd", ts, patches={(1, 1, 0): {99: None, 7: 1}})


@pytest.mark.parametrize("method, march", [("fastsim", "projection"),
                                           ("fastsim", "second-order"),
                                           ("fastsim-modified", "projection")])
def test_recording_of_a_short_run(tmp_path, method, march):
    """A real 0.1 s run of the study's conicity-0.4 scene: the recording has the vehicle's bodies,
    the four tread contacts and their patches, and the adhesion map logged for a step is that
    of the run's method (and march) at the step's recorded inputs, whose totals are the forces
    the simulation applied (the run's fy, to rounding)."""
    from sim import runner, scenario

    toml = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "study_cone_0.40.toml"
    scn = scenario.load(toml).replace(duration_s=0.1, method=method, march=march).validate()
    run = tmp_path / "run"
    summary, _ = runner.run(scn, run)
    assert summary["status"] == "ok"
    path = rerun_log.write_run_recording(run, patch_every=5)
    assert path == run / "recording.rrd"
    z = np.load(run / "timeseries.npz")
    rec = read_back(path)
    n = z["t"].size
    for name in z["body_names"]:
        if np.all(np.isfinite(z["body_pos"][:, list(z["body_names"]).index(name)])):
            assert len(rec[f"/vehicle/{name}"]["Transform3D:translation"]) == n
    assert len(rec["/plots/wheelset_y"]["Scalars:scalars"]) == n
    for c in ("front_left", "front_right", "rear_left", "rear_right"):
        assert len(rec[f"/contacts/{c}_tread/force"]["Scalars:scalars"]) == n
        g = np.array([r[1] for r in rec[f"/contacts/{c}_tread/geometry"]["Scalars:scalars"]])
        assert g.shape == (n, 3)
        assert len(rec[f"/patches/{c}_tread/adhesion"]["Points2D:positions"]) == len(range(0, n, 5))
    k = 10
    args = [float(z[f][k, 1, 1, 0]) for f in ("a", "b", "fn", "xi", "eta", "phi")]
    opt = {"march": march} if march != "projection" else {}
    r = wheelrail.creep_forces(*args, mu=float(z["mu"][k, 1, 1, 0]), method=summary["method"],
                               grid=tuple(summary["grid"]), **opt)
    assert r.fy == pytest.approx(float(z["fy"][k, 1, 1, 0]), rel=1e-9, abs=1e-6)
    rows = rec["/patches/rear_right_tread/adhesion"]
    i = [abs(row[0] - z["t"][k]) < 1e-9 for row in rows["Points2D:positions"]].index(True)
    col = np.array(rows["Points2D:colors"][i][1], dtype=np.uint32)
    green = (col >> 16 & 0xFF) == rerun_log.ADHESION_RGB[1]
    np.testing.assert_array_equal(green, r.adhesion.ravel()[r.pn.ravel() > 0])
    # the traction arrows are (px, -py) of that map, to one scale (float32 in the recording)
    rows = rec["/patches/rear_right_tread/traction"]["Arrows2D:vectors"]
    i = [abs(row[0] - z["t"][k]) < 1e-9 for row in rows].index(True)
    vec = np.array(rows[i][1], float)
    ld = r.pn.ravel() > 0
    ref = np.stack([r.px.ravel()[ld], -r.py.ravel()[ld]], axis=1)
    c = float((vec * ref).sum() / (ref * ref).sum())
    np.testing.assert_allclose(vec, c * ref, rtol=0, atol=1e-5 * np.abs(vec).max())


def _name(w, s, p):
    """Entity name of contact [w, s, p], point 2 the hidden one: ``<front|rear>_<side>_hidden``."""
    return f"{('front', 'rear')[w]}_{('left', 'right')[s]}_{('tread', 'flange', 'hidden')[p]}"


@pytest.fixture(scope="module")
def flange_run(tmp_path_factory):
    """0.1 s of the study's conicity-0.40 scene (S1002-family profiles, not cones) started at
    y0 = 5 mm: the left wheels start on their second contact point and cross a branch jump, so
    the hidden third point carries load (up to ~12 kN) in the first samples
    (docs/conventions.md, "Branches")."""
    from sim import runner, scenario

    toml = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "study_0.40.toml"
    scn = scenario.load(toml).replace(duration_s=0.1, y0_m=0.005).validate()
    run = tmp_path_factory.mktemp("flange_run")
    summary, _ = runner.run(scn, run)
    assert summary["status"] == "ok"
    path = rerun_log.write_run_recording(run, patch_every=2)
    with np.load(run / "timeseries.npz") as z:
        ts = {k: z[k] for k in z.files}
    return summary, ts, read_back(path)


def test_hidden_contact_is_logged_with_the_run_values(flange_run):
    """Every loaded contact is in the recording: the hidden point's entities (`*_hidden`, the
    name docs/conventions.md gives) hold the run's ``<field>_hidden`` arrays sample by sample,
    so a wheel's logged normal forces add up to its total load at a branch jump."""
    _, ts, rec = flange_run
    n = ts["t"].size
    fields = {"fn": ("fn",), "force": ("fx", "fy"), "creepage": ("xi", "eta"), "spin": ("phi",),
              "mz": ("mz",), "semi_axes": ("a", "b"), "geometry": ("gamma", "r", "yr")}
    loaded = [(w, s) for w in range(2) for s in range(2) if np.any(ts["fn_hidden"][:, w, s] > 0)]
    assert loaded                                        # the run does reach a branch jump
    for w, s in loaded:
        c = _name(w, s, 2)
        for ent, keys in fields.items():
            rows = rec[f"/contacts/{c}/{ent}"]["Scalars:scalars"]
            assert len(rows) == n
            np.testing.assert_allclose([r[0] for r in rows], ts["t"], atol=1e-9)
            np.testing.assert_array_equal(np.array([r[1] for r in rows]),
                                          np.stack([ts[k + "_hidden"][:, w, s] for k in keys], 1))
        assert len(rec[f"/patches/{c}/ellipse"]["LineStrips2D:strips"]) == n
    # total load of a wheel from the logged fn entities = slots + hidden point of the run
    w, s = loaded[0]
    pre = f"/contacts/{_name(w, s, 0)[:-5]}"
    tot = sum(np.nan_to_num(np.array([r[1][0] for r in rec[pre + p + "/fn"]["Scalars:scalars"]]))
              for p in ("tread", "flange", "hidden") if pre + p + "/fn" in rec)
    np.testing.assert_allclose(tot, np.nansum(ts["fn"][:, w, s], axis=1) + ts["fn_hidden"][:, w, s],
                               rtol=1e-12)
    # a wheel whose hidden point never carries load gets no hidden entity
    for w in range(2):
        for s in range(2):
            if (w, s) not in loaded:
                assert not any(e.startswith(f"/contacts/{_name(w, s, 2)}")
                               for e in rec)


@pytest.mark.parametrize("point", [1, 2])
def test_patch_maps_of_second_point_and_hidden_point(flange_run, point):
    """The second slot (flange side) and the hidden point get traction/adhesion maps like the
    tread slot, at every patch step where they carry load, and the logged map is FASTSIM's at the
    step's recorded inputs, whose totals are the forces the run applied (the run's fy)."""
    summary, ts, rec = flange_run
    get = (lambda k, i, w, s: ts[k][i, w, s, 1]) if point == 1 else \
        (lambda k, i, w, s: ts[k + "_hidden"][i, w, s])
    steps = range(0, ts["t"].size, 2)
    checked = 0
    for w in range(2):
        for s in range(2):
            on = [i for i in steps if get("fn", i, w, s) > 0]
            c = _name(w, s, point)
            if not on:
                assert f"/patches/{c}/adhesion" not in rec
                continue
            rows = rec[f"/patches/{c}/adhesion"]
            times = np.array([row[0] for row in rows["Points2D:positions"]])
            np.testing.assert_allclose(times, ts["t"][on], atol=1e-9)
            assert len(rec[f"/patches/{c}/traction"]["Arrows2D:vectors"]) == len(on)
            k = on[len(on) // 2]
            args = [float(get(f, k, w, s)) for f in ("a", "b", "fn", "xi", "eta", "phi")]
            r = wheelrail.creep_forces(*args, mu=summary["mu"], method=summary["method"],
                                       grid=tuple(summary["grid"]))
            assert r.fy == pytest.approx(float(get("fy", k, w, s)), rel=1e-9, abs=1e-6)
            i = on.index(k)
            live = r.pn.ravel() > 0
            pos = np.array(rows["Points2D:positions"][i][1])
            np.testing.assert_allclose(pos[:, 0], r.x.ravel()[live] * 1e3, rtol=1e-6, atol=1e-6)
            col = np.array(rows["Points2D:colors"][i][1], dtype=np.uint32)
            green = (col >> 16 & 0xFF) == rerun_log.ADHESION_RGB[1]
            np.testing.assert_array_equal(green, r.adhesion.ravel()[live])
            checked += 1
    assert checked                                       # some wheel loads this point here


def test_hidden_point_of_an_older_run(flange_run, tmp_path):
    """A timeseries with only the hidden point's fn, fx, fy, gamma, delta (runs before the
    runner recorded all its fields) logs those (fn, force) and no hidden patch."""
    _, ts, _ = flange_run
    old = {k: v for k, v in ts.items() if not k.endswith("_hidden")
           or k[:-7] in ("fn", "fx", "fy", "gamma", "delta")}
    patches = rerun_log.compute_patches(old, every=5, grid=(8, 8))
    assert patches and all(key[2] < 2 for key in patches)
    rec = read_back(rerun_log.write_recording(tmp_path / "old.rrd", old, patches=patches))
    hid = [e for e in rec if e.startswith("/contacts/") and "_hidden/" in e]
    assert hid and {e.rsplit("/", 1)[1] for e in hid} == {"fn", "force"}
