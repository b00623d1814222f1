"""The two-axle MjSpec model: parameters documented, scene options, suspension statics."""
from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from models.two_axle import builder as b


def test_every_parameter_has_source_or_reason():
    # Every value in the TOML has its source or reason: each key must sit
    # in a comment block (since the previous blank line or section) saying "source:" or "reason:".
    text = b.PARAMS.read_text().splitlines()
    ok_block = False
    missing = []
    for line in text:
        s = line.strip()
        if not s or s.startswith("["):
            ok_block = False
            continue
        if s.startswith("#"):
            if re.search(r"\b(source|reason):", s):
                ok_block = True
            continue
        key = s.split("=")[0].strip()
        if not ok_block:
            missing.append(key)
    assert not missing, f"parameters without a source/reason comment: {missing}"


def test_committed_xml_is_the_builder_output(tmp_path):
    files = b.write_files(tmp_path)
    for f in files:
        committed = (b.HERE / f.name).read_text()
        assert committed == f.read_text(), f"{f.name} is stale: run python -m models.two_axle.builder"


def test_scene_xml_includes_vehicle():
    m = mujoco.MjModel.from_xml_path(str(b.HERE / "scene.xml"))
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "carbody") >= 0
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


@pytest.mark.parametrize("opts, nv", [
    # elements: carbody 6 + 2 wheelsets (6 + spin 1); links: + 4 springs + 8 links x 2 hinges
    (b.Options(), 6 + 2 * 7),
    (b.Options(spin="prescribed"), 6 + 2 * 6),
    (b.Options(wheelsets="fixed"), 6 + 2 * 1),
    (b.Options(carbody="flexible"), 6 + 2 * 7 + 1),
    (b.Options(suspension="links"), 6 + 2 * 7 + 4 + 16),
    (b.Options(suspension="links", spin="prescribed"), 6 + 2 * 6 + 4 + 16),
    (b.Options(suspension="links", vertical="rigid"), 6 + 2 * 7 + 16),
    (b.Options(suspension="links", wheelsets="fixed"), 6 + 2 * 1 + 4 + 16),
    (b.Options(suspension="links", carbody="flexible"), 6 + 2 * 7 + 4 + 16 + 1),
    (b.Options(vehicle="wheelset"), 7),
    (b.Options(vehicle="wheelset", spin="prescribed"), 6),
])
def test_model_only_what_the_scene_needs(opts, nv):
    m, info = b.build(options=opts)
    assert m.nv == nv
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert m.body_subtreemass[0] == pytest.approx(info.total_mass, rel=1e-12)
    # the runs' build without the visual geoms has the same bodies, inertias and motion
    mv, _ = b.build(options=opts, visual=False)
    assert mv.ngeom == 0 < m.ngeom
    for f in ("body_mass", "body_inertia", "body_ipos", "body_iquat", "dof_armature", "dof_damping"):
        assert np.array_equal(getattr(mv, f), getattr(m, f)), f
    d, dv = mujoco.MjData(m), mujoco.MjData(mv)
    for x in (d, dv):
        x.qvel[:] = 0.01 * np.arange(m.nv)
    mujoco.mj_step(m, d, nstep=20)
    mujoco.mj_step(mv, dv, nstep=20)
    assert np.array_equal(d.qpos, dv.qpos) and np.array_equal(d.qvel, dv.qvel)


def test_bad_option_names_value_and_range():
    with pytest.raises(ValueError, match="spin must be one of"):
        b.Options(spin="locked")
    with pytest.raises(ValueError, match="suspension must be one of"):
        b.Options(suspension="air")
    with pytest.raises(ValueError, match="needs suspension = 'links'"):
        b.Options(vertical="rigid")
    with pytest.raises(ValueError, match="timestep"):
        b.Options(timestep=-1.0)


def test_default_build_has_force_elements_only():
    # no link bodies, no loop constraints, no MuJoCo dry friction: the suspension is the
    # callback's force elements, whose friction states are the act of one zero-gain actuator of
    # user dynamics
    m, info = b.build()
    assert m.neq == 0
    assert not any(m.body(i).name.startswith(("link", "spring")) for i in range(m.nbody))
    assert np.all(m.dof_frictionloss == 0.0)
    assert len(info.points) == 8
    assert m.nu == 1 and m.na == 24 and m.actuator_actnum[0] == 24
    assert np.all(m.actuator_dyntype == mujoco.mjtDyn.mjDYN_USER)
    assert np.all(m.actuator_gainprm == 0.0) and np.all(m.actuator_biasprm == 0.0)
    acts = sorted(a for pt in info.points for a in pt["acts"])
    assert acts == list(range(24))
    m0, info0 = b.build(options=b.Options(link_friction=False, spring_friction=False))
    assert m0.na == 0 and all(pt["acts"] == [-1, -1, -1] for pt in info0.points)


def test_friction_and_bump_stops_present():
    m, _ = b.build(options=b.Options(suspension="links"))
    p = b.load_params()
    j = m.joint("link0_left_front_lat")
    assert m.dof_frictionloss[j.dofadr[0]] == p["link"]["friction_torque"]
    # lateral bump stop: the link angle at which the axle box meets its guard
    assert m.jnt_range[j.id][1] == pytest.approx(np.arcsin(p["axle_guard"]["lateral_clearance"] / p["hanger"]["length"]))
    s = m.joint("spring0_left")
    assert m.dof_frictionloss[s.dofadr[0]] == p["leaf_spring"]["friction_force"]
    assert m.jnt_range[s.id][0] == -p["leaf_spring"]["bump_compression"]


@pytest.mark.parametrize("length", [None, 0.2])
def test_link_suspension_lateral_stiffness_is_the_pendulum_formula(length):
    """Small-amplitude lateral stiffness of the carbody on its 8 hanging links: k = W / L.

    Pendulum formula: a load W hanging on links of length L displaced by d sideways is pulled
    back by W tan(d / L) ~ W d / L. W is the weight carried by the links: carbody plus half of
    each link's own mass (its centre of mass is at mid-length). Friction off (it would add a
    breakout force), wheelsets fixed, force applied at the bracket-pin height (no roll moment).
    At the hanger's length and at 0.2 m: the builder follows the parameter.
    """
    o = b.Options(suspension="links", wheelsets="fixed", link_friction=False, spring_friction=False)
    p = b.load_params()
    if length is not None:
        p["hanger"]["length"] = length
    m, info = b.build(p, options=o)
    p = info.params
    d = mujoco.MjData(m)
    cb = m.body("carbody").id
    da = m.joint("carbody").dofadr[0]
    m.dof_damping[da:da + 6] = 2e5          # quasi-static settling only
    links = [i for i in range(m.nbody) if m.body(i).name.startswith("link")]
    mujoco.mj_forward(m, d)
    zpin = d.xpos[links][:, 2].mean()

    def settle(F):
        # until the lateral position moves < 1 nm in 0.5 s: the overdamped slow mode's time
        # constant grows with L (0.26 s at 0.16 m, 0.53 s at 0.288 m), a fixed 2 s is not enough
        d.xfrc_applied[:] = 0
        r = np.array([0.0, 0.0, zpin]) - d.xipos[cb]
        d.xfrc_applied[cb, :3] = [0, F, 0]
        d.xfrc_applied[cb, 3:] = np.cross(r, [0, F, 0])
        y = d.xpos[links][:, 1].mean()
        for _ in range(40):
            mujoco.mj_step(m, d, nstep=2000)
            y, yp = d.xpos[links][:, 1].mean(), y
            if abs(y - yp) < 1e-9:
                return y
        raise AssertionError(f"not settled in 20 s: last change {y - yp:.3g} m")

    y0 = settle(0.0)
    F = 1000.0
    y1 = settle(F)
    k = F / (y1 - y0)
    W = (p["carbody"]["mass"] + 8 * p["link"]["mass"] / 2) * b.G
    assert k == pytest.approx(W / p["hanger"]["length"], rel=5e-3)


def test_constraint_islands_off_the_vehicle_is_one_island():
    # MuJoCo's island discovery (default since MuJoCo 3.3.6, changelog) splits the constraint
    # problem into disjoint islands of constraints and DOFs. The link loops tie carbody and both
    # wheelsets into ONE island, so discovery is pure overhead and the builder disables it
    # (README, "Numerical options"). Both halves of that claim, on the model: with islands on
    # there is exactly one island, and switching them off leaves the motion unchanged bit for bit.
    m, _ = b.build(options=b.Options(suspension="links"))
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ISLAND
    qpos = []
    for islands in (False, True):
        if islands:
            m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
        d = mujoco.MjData(m)
        d.qvel[m.joint("carbody").dofadr[0] + 1] = 0.05     # some sway: links swing, friction acts
        mujoco.mj_step(m, d, nstep=200)
        assert d.nefc > 0
        assert d.nisland == (1 if islands else 0)
        qpos.append(d.qpos.copy())
    assert np.array_equal(qpos[0], qpos[1])
