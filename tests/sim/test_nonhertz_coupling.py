"""[run] contact = "stripes" | "equivalent-elastic": the vehicle's contact forces from the
non-Hertzian methods on the tabulated undeformed gaps (wheelrail.nonhertz.table)."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from sim import coupling, runner, scenario, scenes

SCN = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "study_0.18.toml"
FLANGE_ANGLE = 0.6      # rad, wheelrail.geometry.FLANGE_ANGLE: steeper contacts are flange contacts


def _tread_loads(ser):
    """Normal force of each wheel's tread contacts (table slots and the hidden third point)."""
    fn = np.nan_to_num(ser["fn"][:, :2])
    g = np.nan_to_num(ser["gamma"][:, :2])
    fh = np.nan_to_num(ser["fn_hidden"][:, :2])
    gh = np.nan_to_num(ser["gamma_hidden"][:, :2])
    return np.sum(np.where(g < FLANGE_ANGLE, fn, 0.0), axis=3) + np.where(gh < FLANGE_ANGLE, fh, 0.0)


def _vertical(ser):
    fz = np.nansum(ser["fn"][:, :2] * np.cos(ser["gamma"][:, :2]), axis=(1, 2, 3))
    return fz + np.nansum(ser["fn_hidden"][:, :2] * np.cos(ser["gamma_hidden"][:, :2]), axis=(1, 2))


@pytest.fixture(scope="module")
def runs():
    # the study's S1002/60E1 scene (sim.scenes.study_scene(0.18)), 90 km/h, 3 mm initial
    # offset, FASTSIM 20 x 20, 0.2 s (a half period of the hunting motion: the wheelsets cross
    # the centre, where the S1002/60E1 contact jumps), RK4 1 ms, logged every step
    base = scenario.load(SCN).replace(duration_s=0.2, log_dt_s=0.001, timestep=1e-3)
    return {c: runner.run(base.replace(contact=c).validate(), record=False)
            for c in ("hertz", "stripes")}


def test_stripes_run_is_ok_and_carries_the_weight(runs):
    summ, ser = runs["stripes"]
    assert summ["status"] == "ok", summ["status_reason"]
    assert summ["contact"] == "stripes"
    assert summ["contact_fallbacks"] == 0          # every contact solved on its sampled gap
    # Newton: over the run the vertical wheel-rail forces carry the weight; their time mean
    # differs from m g only by the change of vertical momentum over 0.2 s (the run starts at
    # the static pose: Hertz's run has -0.21 %). 0.5 % (the brief's bound).
    W = 4 * summ["static_wheel_load_N"]
    assert np.mean(_vertical(ser)) == pytest.approx(W, rel=5e-3)
    # the patch is the method's: STRIPES' half-width differs from Hertz's on these gaps
    assert np.all(np.isfinite(ser["a"])) and np.all(np.isfinite(ser["b"]))


def test_stripes_tread_normal_force_agrees_with_hertz(runs):
    # The wheel loads are set by the vehicle's statics and its (slow) lateral and roll dynamics;
    # the contact law enters only through the contact stiffness (wheel-on-rail bounce at
    # ~180 Hz, Hunt-Crossley-damped, models/two_axle/params.toml). STRIPES' approach on the
    # S1002/60E1 tread differs from Hertz's at the table curvatures by a few per cent (the run
    # starts from Hertz's static sink: -4.6 % in the tread force at t = 0; the methods' areas
    # differ from the exact theory's by 0.4-7 % on these patches, docs/validation/nonhertz.md),
    # so (1) the run-mean tread load of each wheel agrees within 1 % of the static wheel load
    # (measured 0.16 %), and (2) away from the start (t >= 30 ms: > 5 bounce periods) and from
    # the contact jump at the centre (|y| >= 1.5 mm, where the loads switch between branches
    # and the 0.3-0.5 W transients of both runs differ in timing) each sample within 2 %
    # (measured 1.35 %).
    sh, hh = runs["hertz"]
    ss, hs = runs["stripes"]
    assert sh["status"] == "ok"
    W4 = sh["static_wheel_load_N"]
    th, ts = _tread_loads(hh), _tread_loads(hs)
    assert th.shape == ts.shape
    assert np.all(np.abs(ts.mean(axis=0) - th.mean(axis=0)) <= 0.01 * W4)
    t = hh["t"]
    far = (t >= 0.03)[:, None] & (np.abs(hh["wheelset_y"][:, :2]) >= 1.5e-3) \
        & (np.abs(hs["wheelset_y"][:, :2]) >= 1.5e-3)
    assert far.sum() > 50
    d = np.abs(ts - th)
    assert np.all(d[far[:, :, None].repeat(2, axis=2)] <= 0.02 * W4)


def test_contact_needs_fastsim_and_profiles():
    base = scenario.load(SCN)
    with pytest.raises(ValueError, match="contact"):
        base.replace(contact="kalker").validate()
    with pytest.raises(ValueError, match="method"):
        base.replace(contact="stripes", method="linear").validate()
    with pytest.raises(ValueError, match="profiles"):
        base.replace(contact="stripes", profiles="cone", conicity=0.2).validate()
    assert base.validate().contact == "hertz" and base.gap_table() is None


def test_pack_rejects_a_gap_table_of_another_table():
    from models.two_axle import builder
    from wheelrail import tables
    from wheelrail.nonhertz import table as nht
    scn = scenario.load(SCN).replace(contact="stripes").validate()
    tab = scn.table()
    small = tables.build_table(scenes.study_geometry(0.18), y_max=0.002, dy=2e-4)
    gt = nht.build_gap_table(scenes.study_geometry(0.18), small, "stripes", stride=5)
    model, info = builder.build(options=scn.options, nuserdata=coupling.userdata_size(tab.n, gt))
    with pytest.raises(ValueError, match="nodes"):
        coupling.pack(model, info, tab, speed=25.0, method="fastsim", mu=0.3, gap_table=gt)
