"""MjSpec builder of the two-axle vehicle with UIC double-link suspension.

Reads ``params.toml`` (every value there has its source or reason) and builds only what a scene
needs (:class:`Options`):

* ``vehicle = "two_axle"`` (carbody, 8 links, 4 leaf springs, 2 wheelsets) or ``"wheelset"``
  (one free wheelset, nothing else: Klingel's test);
* ``spin = "free"`` (each wheelset's axle is a child body on a hinge about its axis) or
  ``"prescribed"`` (no spin degree of freedom; the coupling uses ``Omega = V / r0``);
  ``spin_inertia_scale`` (default 1) multiplies the free axle's polar moment ``Iyy``: the spin
  follows the rolling radii through a relaxation of time constant about
  ``Iyy / (sum r^2 k_xi)`` (``k_xi`` the longitudinal creep stiffness; 0.5 ms on the study
  scenes), the vehicle's fastest mode, which bounds RK4's step; a scale slows it, at a cost in
  the hunting the scene computes that docs/validation/vehicle.md measures (study_0.18: its
  growth rate moves by 0.7 % at 1.25);
* ``vertical = "elastic"`` (leaf springs on slide joints with stiffness, dry friction
  (``frictionloss``) and bump stops (joint ranges)) or ``"rigid"`` (no spring joint);
* ``wheelsets = "free"`` (6-DOF free joints) or ``"fixed"`` (welded to the world: statics of
  the suspension alone, e.g. the pendulum stiffness). With fixed wheelsets only the lateral
  and yaw suspension is meaningful: each leaf spring is one slide body, so its two eyes move
  together and, with the axle box welded, the carbody's pitch (and the flexible carbody's
  bending) is held only by the softness of the link-closing constraints (pitch 6-16 Hz for
  equality timescales 2-0.5 ms against 3.6 Hz from the springs). With
  free wheelsets the axle box rocks about the axle and pitch comes out at 3.57 Hz;
* ``link_friction`` and ``spring_friction`` switch the Coulomb friction of the link pins and
  of the leaf springs.

Topology (tree + loop closures)::

    world ─ carbody (free) ─ link[w, side, eye] (hinge X, hinge Y at the bracket pin)
          ─ wheelset{w} (free, non-rotating: axle boxes) ─ axle{w} (hinge Y: spin)
                                                         ─ spring{w}{side} (slide Z: leaf spring)
    connect equality: top of each link  ==  eye of its leaf spring

The UIC link hangs from the spring eye, the carbody bracket pin is ``L`` below it: the link is
in tension, a hanging pendulum whose small-amplitude lateral (and longitudinal) stiffness is
``W / L`` for a link load ``W`` (the pendulum formula; checked in tests/models).

MuJoCo's collision is disabled (flag and contype/conaffinity 0): the wheel-rail forces come
only from the ``sim`` callback.
"""
from __future__ import annotations

import dataclasses
import math
import pathlib
import tomllib

import mujoco
import numpy as np

from .hanger import Hanger

HERE = pathlib.Path(__file__).resolve().parent
PARAMS = HERE / "params.toml"
G = 9.81
#: Largest ``Options.spin_inertia_scale``: study_0.18's growth rate moves by 2.8 % per unit of
#: (scale - 1), measured up to 1.5 (docs/validation/vehicle.md); 2 keeps it within 3 %.
SPIN_INERTIA_MAX = 2.0

WHEELSET_NAMES = ("wheelset0", "wheelset1")   # 0 = front (leading, +X), 1 = rear
SIDES = (("left", +1.0), ("right", -1.0))     # side 0 = left (+Y), 1 = right (-Y)
EYES = (("front", +1.0), ("rear", -1.0))


@dataclasses.dataclass(frozen=True)
class Options:
    vehicle: str = "two_axle"        # "two_axle" | "wheelset"
    spin: str = "free"               # "free" | "prescribed"
    vertical: str = "elastic"        # "elastic" | "rigid"
    wheelsets: str = "free"          # "free" | "fixed"
    carbody: str = "rigid"           # "rigid" | "flexible" (first vertical bending, two halves)
    suspension: str = "elements"     # "elements" (force elements) | "links" (link bodies, loops)
    link_friction: bool = True
    spring_friction: bool = True
    timestep: float = 2.5e-4
    integrator: str = "RK4"          # "RK4" | "Euler" (implicit ones ignore callback forces)
    spin_inertia_scale: float = 1.0  # factor on the free axle's polar moment Iyy, in [1, 2]

    def __post_init__(self):
        allowed = {"vehicle": ("two_axle", "wheelset"), "spin": ("free", "prescribed"),
                   "vertical": ("elastic", "rigid"), "wheelsets": ("free", "fixed"),
                   "carbody": ("rigid", "flexible"), "suspension": ("elements", "links"),
                   "integrator": ("RK4", "Euler", "implicit", "implicitfast")}
        for k, vals in allowed.items():
            if getattr(self, k) not in vals:
                raise ValueError(f"{k} must be one of {vals}, got {getattr(self, k)!r}")
        if self.suspension == "elements" and self.vertical == "rigid":
            raise ValueError("vertical = 'rigid' needs suspension = 'links' (the element build's "
                             "vertical connection is the leaf spring)")
        k = self.spin_inertia_scale
        if isinstance(k, bool) or not isinstance(k, (int, float)) or not 1.0 <= k <= SPIN_INERTIA_MAX:
            raise ValueError(f"spin_inertia_scale must be a number in [1, {SPIN_INERTIA_MAX:g}] (a factor "
                             f"on the axle's polar moment), got {k!r}")
        if k != 1.0 and self.spin != "free":
            raise ValueError(f"spin_inertia_scale = {k!r} needs spin = 'free' (a prescribed spin has "
                             f"no spin inertia to scale), got spin = {self.spin!r}")
        if not (0.0 < self.timestep <= 0.01):
            raise ValueError(f"timestep must be in (0, 0.01] s, got {self.timestep!r}")


def load_params(path: str | pathlib.Path | None = None) -> dict:
    """The parameter TOML as a dict (default: ``models/two_axle/params.toml``)."""
    with open(path or PARAMS, "rb") as f:
        return tomllib.load(f)


def check_params(p: dict) -> None:
    """The relations between parameters the geometry needs (ValueError naming the values): the
    guard clearances are link angles ``asin(clearance / L)`` in the physical-link build, so the
    hanger must be longer than its clearances; the hanger's geometry must fit
    (:class:`models.two_axle.hanger.Hanger`); friction models are named; Poisson's ratio of the
    contact must lie in [0, 0.5)."""
    hanger_of(p)
    L = p["hanger"]["length"]
    for k in ("lateral_clearance", "longitudinal_clearance"):
        c = p["axle_guard"][k]
        if not 0.0 < c < L:
            raise ValueError(f"axle_guard.{k} = {c!r} m must lie in (0, hanger.length = {L!r} m)")
    for sec in ("hanger", "leaf_spring"):
        fm = p[sec]["friction_model"]
        if fm not in ("jenkins", "dahl"):
            raise ValueError(f"{sec}.friction_model must be 'jenkins' or 'dahl', got {fm!r}")
    ls = p["leaf_spring"]
    if not 0.0 <= ls["friction_coefficient"] < 1.0:
        raise ValueError(f"leaf_spring.friction_coefficient must be in [0, 1), got {ls['friction_coefficient']!r}")
    if not ls["stick_stiffness"] > 0.0:
        raise ValueError(f"leaf_spring.stick_stiffness must be > 0 N/m, got {ls['stick_stiffness']!r}")
    if not p["hanger"]["stick_stiffness_factor"] > 0.0:
        raise ValueError("hanger.stick_stiffness_factor must be > 0, got "
                         f"{p['hanger']['stick_stiffness_factor']!r}")
    nu = p["contact"]["nu"]
    if not 0.0 <= nu < 0.5:
        raise ValueError(f"contact.nu must be in [0, 0.5), got {nu!r}")
    fr = p["friction"]
    if not 0.0 < fr["dmin"] <= fr["dmax"] < 1.0:
        raise ValueError(f"friction.dmin = {fr['dmin']!r} and friction.dmax = {fr['dmax']!r} must "
                         "satisfy 0 < dmin <= dmax < 1 (MuJoCo's constraint impedance)")


def hanger_of(p: dict) -> Hanger:
    """The hanger of the parameter set (``[hanger]``)."""
    h = p["hanger"]
    return Hanger(inner_length=h["inner_length"], eye_radius=h["eye_radius"],
                  pin_radius=h["pin_radius"], length=h["length"], mu=h["seat_friction"],
                  n_links=int(h["n_links"]))


@dataclasses.dataclass
class Info:
    """What the coupling and the runs need to know about a built model (names, loads)."""

    options: Options
    params: dict
    wheelsets: list[str]
    axles: list[str | None]          # spinning child body per wheelset (None: prescribed spin)
    total_mass: float = 0.0          # kg, everything resting on the rails
    spring_load: float = 0.0         # N, static load of one leaf spring
    link_load: float = 0.0           # N, static tension of one link
    #: suspension points of the element build (one per spring eye; sim.suspension packs them)
    points: list = dataclasses.field(default_factory=list)

    @property
    def n_wheelsets(self) -> int:
        return len(self.wheelsets)


def _inertial(body, mass, diag, pos=(0.0, 0.0, 0.0)):
    body.mass = float(mass)
    body.inertia = [float(v) for v in diag]
    body.ipos = list(pos)
    body.explicitinertial = True


def _visual(body, group: int = 1, **kw):
    g = body.add_geom(**kw)
    g.contype = 0
    g.conaffinity = 0
    g.group = group
    return g


def build_spec(params: dict | None = None, options: Options | None = None, *,
               nuserdata: int = 0, visual: bool = True) -> tuple[mujoco.MjSpec, Info]:
    """Build the MjSpec for ``options`` from ``params`` (default file).

    ``nuserdata`` reserves ``mjData.userdata`` for the coupling's parameters (sim.coupling).
    ``visual=False`` leaves out the geoms: they are all visual (no collision, and every body's
    inertia is explicit), so the dynamics are the same and MuJoCo has no geom poses to compute.
    """
    spec, info = _build_spec(params, options, nuserdata)
    if not visual:
        for g in list(spec.geoms):
            spec.delete(g)
    return spec, info


def _build_spec(params, options, nuserdata):
    p = params or load_params()
    check_params(p)
    o = options or Options()
    spec = mujoco.MjSpec()
    spec.modelname = p["vehicle"]["name"] + ("_wheelset" if o.vehicle == "wheelset" else "")
    spec.option.timestep = o.timestep
    spec.option.integrator = {"Euler": mujoco.mjtIntegrator.mjINT_EULER,
                              "RK4": mujoco.mjtIntegrator.mjINT_RK4,
                              "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                              "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}[o.integrator]
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    # Constraint islands off: the vehicle is ONE island (the link loops join carbody and both
    # wheelsets; the lone wheelset has no constraint), so island discovery is pure overhead.
    # Same trajectory bit for bit, MuJoCo's RK4 step ~10 % cheaper (README, "Numerical options").
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    spec.compiler.autolimits = True
    spec.compiler.degree = False          # every angle in this builder is in radians
    spec.nuserdata = int(nuserdata)
    world = spec.worldbody

    r0 = p["track"]["r0"]
    l0 = p["track"]["l0"]
    ws = p["wheelset"]
    ab = p["axlebox"]
    ls = p["leaf_spring"]
    lk = p["link"]
    cb = p["carbody"]
    spin_free = o.spin == "free"
    a = ws["semi_wheelbase"]
    n_ws = 1 if o.vehicle == "wheelset" else 2
    xs = [0.0] if n_ws == 1 else [+a, -a]

    info = Info(options=o, params=p, wheelsets=[], axles=[])
    elements = o.suspension == "elements"
    m_links = 8 * lk["mass"]
    info.link_load = (cb["mass"] + m_links) * G / 8.0 if n_ws == 2 else 0.0
    info.spring_load = (cb["mass"] + m_links) * G / 4.0 + ls["mass"] * G if n_ws == 2 else 0.0

    rot_mass = ws["mass"]
    rot_I = [ws["Ixx"], ws["Iyy"], ws["Izz"]]
    box_mass = 2 * ab["mass"]
    yb = ab["lateral_semi_spacing"]
    box_I = [box_mass * yb ** 2, 2.0, box_mass * yb ** 2]
    if elements and n_ws == 2:
        # the leaf springs sit on the axle boxes: their mass moves with the box (a rod of length
        # 2 e along x at y = +-yb each); a hanger's mass moves half with each of its ends (a
        # pendulum's centre of mass at mid-length): half of the 4 hangers to the box
        ms, e = ls["mass"], ls["eye_semi_length"]
        box_mass += 2 * ms + 2 * lk["mass"]
        box_I = [box_I[0] + 2 * ms * yb ** 2, box_I[1] + 2 * ms * e ** 2 / 3,
                 box_I[2] + 2 * ms * (yb ** 2 + e ** 2 / 3)]

    for w, x in enumerate(xs):
        name = WHEELSET_NAMES[w]
        body = world.add_body(name=name, pos=[x, 0.0, r0])
        info.wheelsets.append(name)
        if o.wheelsets == "free":
            body.add_freejoint(name=name)
        if spin_free:
            _inertial(body, box_mass, box_I)
            axle = body.add_body(name=f"axle{w}")
            # spin_inertia_scale: the axle's polar moment itself (an armature on the hinge would
            # not do: the fastest mode turns the axle with its light axle boxes, the hinge still)
            _inertial(axle, rot_mass, [rot_I[0], o.spin_inertia_scale * rot_I[1], rot_I[2]])
            axle.add_joint(name=f"spin{w}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
            info.axles.append(axle.name)
            wheel_parent = axle
        else:
            _inertial(body, box_mass + rot_mass,
                      [box_I[0] + rot_I[0], box_I[1] + rot_I[1], box_I[2] + rot_I[2]])
            info.axles.append(None)
            wheel_parent = body
        _visual(wheel_parent, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.08, l0 + 0.2, 0],
                quat=[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0], rgba=[0.5, 0.5, 0.55, 1])
        for _, sy in SIDES:
            _visual(wheel_parent, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r0, 0.07, 0],
                    pos=[0, sy * l0, 0], quat=[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0],
                    rgba=[0.35, 0.35, 0.4, 1])
            # spoke marker so spin is visible
            _visual(wheel_parent, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.8 * r0, 0.072, 0.03],
                    pos=[0, sy * l0, 0], rgba=[0.8, 0.6, 0.2, 1])
        if n_ws == 1:
            continue
        for _, sy in SIDES:
            _visual(body, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.15, 0.1, 0.15], pos=[0, sy * yb, 0],
                    rgba=[0.2, 0.25, 0.6, 1])

    if n_ws == 2:
        carbody = world.add_body(name="carbody", pos=[0.0, 0.0, cb["cg_height"]])
        carbody.add_freejoint(name="carbody")
        hs = cb["half_size"]
        halves = {+1: carbody, -1: carbody}
        m_car = cb["mass"] + (0.5 * m_links if elements else 0.0)
        if o.carbody == "rigid":
            _inertial(carbody, m_car, [cb["Ixx"], cb["Iyy"], cb["Izz"]])
        else:
            # first vertical bending: two rigid halves (front = the free body, rear on a hinge
            # about Y at the middle) with a rotational spring tuned to the bending frequency
            mh = 0.5 * m_car
            lx = hs[0]                          # half length of the carbody = length of a half
            Ih = [0.5 * cb["Ixx"], mh * (lx ** 2 + (2 * hs[2]) ** 2) / 12, mh * (lx ** 2 + (2 * hs[1]) ** 2) / 12]
            _inertial(carbody, mh, Ih, pos=[+0.5 * lx, 0, 0])
            rear = carbody.add_body(name="carbody_rear")
            _inertial(rear, mh, Ih, pos=[-0.5 * lx, 0, 0])
            bend = rear.add_joint(name="carbody_bending", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
            # free-free bending of two equal halves: each turns by phi/2 about its own centre of
            # mass (the total momentum stays zero), so T = Ic (phi'/2)^2 and V = k phi^2 / 2 give
            # omega^2 = 2 k / Ic, i.e. k = Ic omega^2 / 2 (the suspension adds a little)
            w = 2 * math.pi * cb["bending_frequency"]
            bend.stiffness = [0.5 * Ih[1] * w ** 2, 0.0, 0.0]
            bend.damping = [2 * cb["bending_damping_ratio"] * 0.5 * Ih[1] * w, 0.0, 0.0]
            halves[-1] = rear
        frame_z = r0 + ls["eye_height_above_axle"] - p["hanger"]["length"] - cb["cg_height"]
        _visual(carbody, group=2, type=mujoco.mjtGeom.mjGEOM_BOX, size=[hs[0], hs[1], hs[2] * 0.5],
                pos=[0, 0, frame_z + 0.15 + hs[2] * 0.5], rgba=[0.55, 0.15, 0.1, 0.18])
        # underframe (the "frame" carrying the spring brackets)
        for sy in (+1.0, -1.0):
            _visual(carbody, group=2, type=mujoco.mjtGeom.mjGEOM_BOX, size=[hs[0], 0.08, 0.12],
                    pos=[0, sy * yb, frame_z + 0.06], rgba=[0.15, 0.15, 0.15, 1])
        if elements:
            _element_suspension(spec, p, o, info, halves, xs)
        else:
            _link_suspension(spec, p, o, info, halves, xs)
        info.total_mass = (cb["mass"] + 0.5 * m_links + n_ws * (rot_mass + box_mass) if elements
                           else cb["mass"] + m_links + n_ws * (rot_mass + box_mass + 2 * ls["mass"]))
    else:
        info.total_mass = rot_mass + box_mass
    return spec, info


def _link_suspension(spec, p, o, info, halves, xs):
    """The physical-link build: a leaf-spring slide body per axle box side and one pendulum body
    per spring eye (hinges X and Y at the bracket pin, MuJoCo frictionloss and joint ranges),
    closed on the spring eye by a connect equality."""
    r0 = p["track"]["r0"]
    ls, lk, cb, ag, fr = p["leaf_spring"], p["link"], p["carbody"], p["axle_guard"], p["friction"]
    # MuJoCo's soft dry-friction constraint of every friction-loss joint (params.toml [friction])
    sref = [fr["timescale"], 1.0]
    simp = [fr["dmin"], fr["dmax"], 0.001, 0.5, 2.0]
    yb = p["axlebox"]["lateral_semi_spacing"]
    L = p["hanger"]["length"]
    ang_lat = math.asin(ag["lateral_clearance"] / L)
    ang_lon = math.asin(ag["longitudinal_clearance"] / L)
    e = ls["eye_semi_length"]
    for w, x in enumerate(xs):
        wb = spec.body(WHEELSET_NAMES[w])
        for sname, sy in SIDES:
            sp = wb.add_body(name=f"spring{w}_{sname}", pos=[0, sy * yb, ls["eye_height_above_axle"]])
            _inertial(sp, ls["mass"], [ls["mass"] * e ** 2 / 3 * 0.1, ls["mass"] * e ** 2 / 3,
                                       ls["mass"] * e ** 2 / 3])
            _visual(sp, type=mujoco.mjtGeom.mjGEOM_BOX, size=[e, 0.05, 0.03], pos=[0, 0, -0.05],
                    rgba=[0.3, 0.6, 0.3, 1])
            if o.vertical == "elastic":
                j = sp.add_joint(name=f"spring{w}_{sname}", type=mujoco.mjtJoint.mjJNT_SLIDE,
                                 axis=[0, 0, 1])
                k = ls["stiffness"]
                j.stiffness = [k, 0.0, 0.0]
                j.springref = info.spring_load / k
                j.damping = [ls["damping"], 0.0, 0.0]
                j.frictionloss = ls["friction_force"] if o.spring_friction else 0.0
                j.solref_friction = sref
                j.solimp_friction = simp
                j.range = [-ls["bump_compression"], ls["bump_extension"]]
                j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            for ename, ex in EYES:
                sp.add_site(name=f"eye{w}_{sname}_{ename}", pos=[ex * e, 0, 0], size=[0.02, 0, 0])
                lb = halves[+1 if x > 0 else -1].add_body(
                    name=f"link{w}_{sname}_{ename}",
                    pos=[x + ex * e, sy * yb, r0 + ls["eye_height_above_axle"] - L - cb["cg_height"]])
                _inertial(lb, lk["mass"], [lk["mass"] * L ** 2 / 12, lk["mass"] * L ** 2 / 12, 1e-3],
                          pos=[0, 0, L / 2])
                for jn, axis, rng in (("lat", [1, 0, 0], ang_lat), ("lon", [0, 1, 0], ang_lon)):
                    hj = lb.add_joint(name=f"link{w}_{sname}_{ename}_{jn}",
                                      type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis)
                    hj.frictionloss = lk["friction_torque"] if o.link_friction else 0.0
                    hj.solref_friction = sref
                    hj.solimp_friction = simp
                    hj.range = [-rng, rng]
                    hj.limited = mujoco.mjtLimited.mjLIMITED_TRUE
                _visual(lb, type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, L],
                        size=[0.015, 0, 0], rgba=[0.9, 0.8, 0.1, 1])
                eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_CONNECT, name=f"link{w}_{sname}_{ename}")
                eq.name1 = lb.name
                eq.name2 = sp.name
                eq.objtype = mujoco.mjtObj.mjOBJ_BODY
                eq.data[0:3] = [0.0, 0.0, L]
                eq.solref = [p["equality"]["timescale"], p["equality"]["dampratio"]]
                eq.solimp = [float(v) for v in p["equality"]["solimp"]]


FRICTION_MODELS = {"jenkins": 0, "dahl": 1}     # sim.suspension's element kinds


def _element_suspension(spec, p, o, info, halves, xs):
    """The element build: one suspension point per spring eye between the axle box (the
    wheelset's non-rotating body, carrying the leaf spring) and the carbody, described in
    ``info.points`` for :mod:`sim.suspension`; the friction elements' states are the
    components of ``mjData.act`` of one zero-gain actuator of user dynamics (``actdim`` = their
    count), in the order ``info.points[i]["acts"]`` gives."""
    r0 = p["track"]["r0"]
    ls, hg, ag, cb = p["leaf_spring"], p["hanger"], p["axle_guard"], p["carbody"]
    yb = p["axlebox"]["lateral_semi_spacing"]
    e = ls["eye_semi_length"]
    h_eye = ls["eye_height_above_axle"]
    el = hanger_of(p).element()
    k1 = el.k1_per_N * hg["stick_stiffness_factor"]
    kind_h = FRICTION_MODELS[hg["friction_model"]]
    w0 = (cb["mass"] + 4 * p["link"]["mass"]) * G / 8.0     # static load of one eye (N)

    def hanger_row(clearance, friction):
        return [k1 if friction else 0.0, el.k2_per_N, el.fd_per_N if friction else 0.0,
                kind_h, clearance, ag["stop_stiffness"]]

    n_act = [0]

    def state(name):
        """A friction element's state: the next component of the states' actuator (its index)."""
        n_act[0] += 1
        return n_act[0] - 1

    for w, x in enumerate(xs):
        for sname, sy in SIDES:
            for ename, ex in EYES:
                tag = f"{w}_{sname}_{ename}"
                acts = [-1, -1, -1]
                if o.link_friction:
                    acts[0] = state(f"hanger{tag}_lat")
                    acts[1] = state(f"hanger{tag}_lon")
                if o.spring_friction:
                    acts[2] = state(f"spring{tag}")
                pw = [ex * e, sy * yb, h_eye]
                pc = [x + ex * e, sy * yb, r0 + h_eye - cb["cg_height"]]
                info.points.append(dict(
                    name=tag, wheelset=w, rear=x < 0 and halves[-1] is not halves[+1],
                    pc=pc, pw=pw, wheelset_x=x, wheelset_z=r0,
                    kv=0.5 * ls["stiffness"], cv=0.5 * ls["damping"], w0=w0,
                    mu_leaf=ls["friction_coefficient"] if o.spring_friction else 0.0,
                    k1v=0.5 * ls["stick_stiffness"], kindv=FRICTION_MODELS[ls["friction_model"]],
                    comp=ls["bump_compression"], ext=ls["bump_extension"], ksv=ag["stop_stiffness"],
                    lat=hanger_row(ag["lateral_clearance"], o.link_friction),
                    lon=hanger_row(ag["longitudinal_clearance"], o.link_friction),
                    acts=acts))
                body = halves[+1 if x > 0 else -1]
                _visual(body, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                        fromto=[pc[0], pc[1], pc[2] - hg["length"], pc[0], pc[1], pc[2]],
                        size=[0.015, 0, 0], rgba=[0.9, 0.8, 0.1, 1])
        wb = spec.body(WHEELSET_NAMES[w])
        for _, sy in SIDES:
            _visual(wb, type=mujoco.mjtGeom.mjGEOM_BOX, size=[e, 0.05, 0.03],
                    pos=[0, sy * yb, h_eye - 0.05], rgba=[0.3, 0.6, 0.3, 1])
    if n_act[0]:
        # one zero-gain actuator of user dynamics holds every state: MuJoCo's actuation stage
        # and the act-dynamics callback then run once per evaluation, not once per element
        a = spec.add_actuator(name="friction_states", trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              target="carbody")
        a.dyntype = mujoco.mjtDyn.mjDYN_USER
        a.actdim = n_act[0]
        a.gainprm[0] = 0.0
        a.biasprm[:] = 0.0
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    info.link_load = w0
    info.spring_load = 2 * w0


def build(params: dict | None = None, options: Options | None = None, *,
          nuserdata: int = 0, visual: bool = True) -> tuple[mujoco.MjModel, Info]:
    spec, info = build_spec(params, options, nuserdata=nuserdata, visual=visual)
    return spec.compile(), info


def scene_xml(vehicle_file: str = "vehicle.xml") -> str:
    """A scene that includes the vehicle: straight track (visual rails), light, camera."""
    return f"""<mujoco model="two_axle scene">
  <!-- Straight ideal track. Rails are visual only: wheel-rail forces come from sim's callback. -->
  <include file="{vehicle_file}"/>
  <statistic center="0 0 1" extent="8"/>
  <visual><headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="135" elevation="-20" offwidth="1600" offheight="900"/></visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="0.95 0.95 1" width="256" height="256"/>
    <texture name="ground" type="2d" builtin="checker" rgb1="0.45 0.42 0.38" rgb2="0.5 0.47 0.42" width="300" height="300"/>
    <material name="ground" texture="ground" texrepeat="20 20"/>
  </asset>
  <worldbody>
    <light pos="0 0 12" dir="0 0 -1" directional="true"/>
    <geom name="ballast" type="plane" size="60 4 0.1" pos="0 0 -0.2" material="ground" contype="0" conaffinity="0"/>
    <geom name="rail_left" type="box" size="60 0.036 0.086" pos="0 0.75 -0.086" rgba="0.6 0.6 0.65 1" contype="0" conaffinity="0"/>
    <geom name="rail_right" type="box" size="60 0.036 0.086" pos="0 -0.75 -0.086" rgba="0.6 0.6 0.65 1" contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
"""


def write_files(out_dir: str | pathlib.Path = HERE) -> list[pathlib.Path]:
    """(Re)generate ``vehicle.xml`` (default options) and ``scene.xml``."""
    out_dir = pathlib.Path(out_dir)
    spec, _ = build_spec()
    spec.compile()
    xml = spec.to_xml()
    v = out_dir / "vehicle.xml"
    v.write_text(xml)
    s = out_dir / "scene.xml"
    s.write_text(scene_xml())
    return [v, s]


def initial_qpos(model: mujoco.MjModel, info: Info, table, y_init: float, *, yaw_init: float = 0.0,
                 fn_static: float | None = None, estar: float | None = None,
                 carbody_y: float | None = None) -> np.ndarray:
    """A consistent initial configuration: wheelsets shifted laterally by ``y_init``.

    Each wheelset is put on its rigid-contact pose of ``table`` (roll0, z0 at ``y_init``), sunk by
    the Hertz approach of its static wheel load; the carbody at lateral ``carbody_y`` (default
    ``y_init``: the whole vehicle shifted, links vertical; 0: only the wheelsets offset, links
    tilted); springs and links take the positions that close every loop exactly (no initial
    constraint violation).
    """
    from wheelrail.kernels import F_A, F_B, F_GAP, GAP_PRESENT, hertz_ab
    p = info.params
    q = model.qpos0.copy()
    data = mujoco.MjData(model)
    out, pose = table.lookup(y_init)
    roll0, z0 = float(pose[0]), float(pose[1])
    E = p["contact"]["E"]
    nu = p["contact"]["nu"]
    Es = estar or E / (2.0 * (1.0 - nu ** 2))
    W = fn_static if fn_static is not None else info.total_mass * G / (2 * info.n_wheelsets)
    sinks = []
    for side in range(2):       # the touching point of each wheel (gap 0), Hertz approach at W
        k = int(np.argmin(out[side, :, F_GAP]))
        if out[side, k, F_GAP] >= GAP_PRESENT or out[side, k, F_A] <= 0 or out[side, k, F_B] <= 0:
            raise ValueError(f"the contact table has no contact on side {side} at y = {y_init} m")
        _, _, _, dl = hertz_ab(out[side, k, F_A], out[side, k, F_B], W, Es)
        sinks.append(dl / math.cos(out[side, k, 1]))
    sink = 0.5 * (sinks[0] + sinks[1])
    for w, name in enumerate(info.wheelsets):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            continue
        adr = model.jnt_qposadr[jid]
        q[adr + 0] = model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)][0]
        q[adr + 1] = y_init
        q[adr + 2] = z0 - sink
        quat = np.empty(4)
        mujoco.mju_euler2Quat(quat, np.array([roll0, 0.0, yaw_init]), "XYZ")
        q[adr + 3:adr + 7] = quat
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "carbody")
    if cid >= 0:
        adr = model.jnt_qposadr[cid]
        q[adr + 1] = y_init if carbody_y is None else carbody_y
        q[adr + 2] = model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "carbody")][2] - sink
        _close_loops(model, data, q)
    return q


def _close_loops(model, data, q, iters: int = 6):
    """Set spring slides and link angles so that every link top meets its spring eye."""
    L = None
    for _ in range(iters):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for eq in range(model.neq):
            lb = model.eq_obj1id[eq]
            sb = model.eq_obj2id[eq]
            if L is None:
                L = float(model.eq_data[eq, 2])
            # eye position in world (the anchor point on the spring body)
            eye = data.xpos[sb] + data.xmat[sb].reshape(3, 3) @ model.eq_data[eq, 3:6]
            # bracket pin of the link (its frame origin) at zero link angles
            pin = data.xpos[model.body_parentid[lb]] + data.xmat[model.body_parentid[lb]].reshape(3, 3) @ model.body_pos[lb]
            Rc = data.xmat[model.body_parentid[lb]].reshape(3, 3)
            d = Rc.T @ (eye - pin)
            # vertical mismatch: move the spring slide (both eyes of a spring see ~the same)
            jadr = model.body_jntadr[sb]
            if jadr >= 0 and model.jnt_type[jadr] == mujoco.mjtJoint.mjJNT_SLIDE:
                dz = math.sqrt(max(L * L - d[0] ** 2 - d[1] ** 2, 1e-12)) - d[2]
                q[model.jnt_qposadr[jadr]] += 0.5 * dz        # two eyes per spring
            dn = d / np.linalg.norm(d)
            beta = math.asin(max(-1.0, min(1.0, dn[0])))
            alpha = math.atan2(-dn[1], dn[2])
            ja = model.body_jntadr[lb]
            q[model.jnt_qposadr[ja]] = alpha
            q[model.jnt_qposadr[ja + 1]] = beta
    return q


if __name__ == "__main__":
    for f in write_files():
        print("wrote", f)
