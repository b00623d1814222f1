"""Scenario files (TOML): what a run simulates. See ``sim/scenarios/*.toml`` for examples.

::

    [scene]            # which degrees of freedom and effects exist (models.two_axle.Options)
    vehicle = "two_axle"          # "two_axle" | "wheelset"
    spin = "free"                 # "free" | "prescribed"
    spin_inertia_scale = 1.0      # factor in [1, 2] on the axle's polar moment (spin free):
                                  #   slows the spin's 0.5 ms relaxation, the mode that bounds
                                  #   RK4's step, at a measured cost (models/two_axle/builder.py)
    vertical = "elastic"          # "elastic" | "rigid"
    carbody = "rigid"             # "rigid" | "flexible" (first vertical bending mode)
    suspension = "elements"       # "elements": hangers and leaf springs as force elements with
                                  #   friction states (sim.suspension) | "links": link bodies on
                                  #   hinges, loop constraints, MuJoCo frictionloss
    link_friction = true
    spring_friction = true

    [track]            # straight ideal track
    profiles = "study"            # "study": the reference study's scene of this conicity
                                  #   (sim.scenes.study_scene: S1002/60E1, worn S1002/60E1)
                                  # "cone": exact cone of this conicity (analytic)
                                  # "table": a saved table (needs table)
                                  # "files": profile files (the default when wheel, rail given)
    conicity = 0.4                # equivalent conicity (0.05, 0.18, 0.4 for "study")
    table = "path/to/table.npz"   # a saved wheelrail.tables.ContactTable (relative to the file)
    wheel = "path/wheel.prw"      # "files": wheel (.prw, .whl) and rail (.prr, .ban) profile
    rail = "path/rail.prr"        #   files, relative to the scenario file; the contact table is
                                  #   built on first use and cached (sim/own_profiles.py)
    wheel_right = "path/w.whl"    # optional: another right wheel / right rail, each in its own
    rail_right = "path/r.ban"     #   outward coordinates (as measured on that side)
    inclination = 0.0             # rad, the rails' cant applied to the rail files (0: as laid)
    gauge = 1.435                 # m, measured 14 mm below the top of rail
    flange_back = 1.360           # m

    [run]
    speed_kmh = 90.0
    y0_m = 0.003                  # initial lateral offset of the wheelsets
    release = "vehicle"           # "vehicle": the carbody shifted by y0_m too (links start
                                  #   vertical) | "wheelsets": the carbody centred, only the
                                  #   wheelsets offset (as the reference study releases them;
                                  #   hangers start tilted)
    yaw0_rad = 0.0
    method = "fastsim"            # "linear" | "fastsim" | "fastsim-elliptic" | "fastsim-modified" |
                                  #   "fastrip" | "polach" | "exact" | "exact-table" | "none"
    contact = "hertz"             # normal contact: "hertz" (table curvatures) |
                                  #   "stripes" | "equivalent-elastic" (wheelrail.nonhertz on the
                                  #   undeformed gaps, wheelrail.nonhertz.table; they give the
                                  #   tangential forces too: method must be "fastsim" or "none";
                                  #   needs profiles = "study" with conicity 0.18 or 0.4)
    grid = [20, 20]               # FASTSIM/exact discretisation (mx, my)
    flexibility = "three"         # FASTSIM with contact "hertz": "three" (eq. 8) | "single"
    march = "projection"          # FASTSIM's slip march: "projection" (Kalker) | "second-order"
    exact_ftol = 1e-4             # method "exact": TANG's force-step stopping test in mu fn,
                                  #   [0, 1e-3]; 1e-4 when not set (force error < 1e-4 mu fn);
                                  #   0: the max-step test alone (sim.coupling.pack)
    mu = 0.3
    duration_s = 10.0
    dt_s = 2.5e-4
    integrator = "RK4"            # "RK4" | "Euler" (implicit integrators ignore callback forces)
    log_dt_s = 0.005

    [critical_speed]   # python -m sim critical-speed
    v_lo_kmh = 40.0
    v_hi_kmh = 200.0
    tol_kmh = 2.0
    duration_s = 6.0

    [params.link]      # overrides of the vehicle's parameter file (models/two_axle/params.toml),
    length = 0.288     #   one table per section there; numbers only, each of its default's sign

In a sweep file (sim/sweep.py) or :meth:`Scenario.replace` an override is the field
``"params.<section>.<key>"``, e.g. ``"params.hanger.seat_friction" = [0.1, 0.3]``.
"""
from __future__ import annotations

import dataclasses
import math
import pathlib
import tomllib

from models.two_axle.builder import Options, check_params, load_params
from wheelrail.kernels import CONTACT_IDS, METHOD_NAMES

from . import own_profiles

PROFILES = ("study", "cone", "table", "files")
METHODS = METHOD_NAMES           # creep-force methods (the table: wheelrail.kernels.CREEP_METHODS)
CONTACTS = tuple(CONTACT_IDS)     # normal-contact models (the table: wheelrail.kernels.CONTACT_IDS)
#: methods that take FASTSIM's flexibility and march (the others fix their own)
FASTSIM_OPTION_METHODS = ("fastsim", "fastsim-elliptic")
FLEXIBILITIES = ("three", "single")      # sim.coupling.pack: FASTSIM's L1, L2, L3 (eq. 8) or one L
#: FASTSIM's slip march (sim.coupling.pack; wheelrail.fastsim, option march): Kalker's radial
#: projection, first order in the slip zone, or the second-order march
MARCHES = ("projection", "second-order")
#: MuJoCo integrators a scenario may use. The implicit ones ("implicit", "implicitfast") are
#: left out: their implicit part never includes callback forces, and every stiff force of this
#: model (creep, Hertz) comes from the passive-force callback, so they integrate those forces
#: exactly as semi-implicit Euler does (bit-identical runs, docs/validation/vehicle.md).
INTEGRATORS = ("RK4", "Euler")
#: initial condition: the whole vehicle offset by y0_m, or only its wheelsets
RELEASES = ("vehicle", "wheelsets")
#: Largest initial yaw (rad): the contact table's first-order yaw lead agrees with the exact
#: yawed contact search on the tread within 20 um up to 20 mrad, on the flange within 2 % up
#: to 4 mrad (its remainder grows as yaw^3 there; wheelrail.kernels.yaw_lead,
#: tests/wheelrail/test_tables.py).
YAW0_MAX_RAD = 0.02
#: Friction coefficient range. wheelrail's creep-force kernels hold for any mu >= 0 (the
#: Coulomb bound is linear in mu) and are property-tested over 0-1; values in (1, 2] are not
#: wheel-rail friction but are kept as a numerical device that holds the creep forces in the
#: linear regime (tests/sim/test_exact_coupling.py runs mu = 2).
MU_RANGE = (0.0, 2.0)
#: Largest time step (s) per integrator. The creep and Hertz forces come from the passive-force
#: callback, i.e. explicitly in time: beyond the RK4 stability limit of a scene's fastest mode
#: a run is wrong (a bounded, sawtoothing mode) or blows up. That mode is a wheelset's spin
#: against its longitudinal creep (its rate ~ creep stiffness / (V Iyy), so it is faster at
#: lower speed and slower with ``spin_inertia_scale``) or its bounce on the Hertzian contact;
#: ``python -m sim max-dt SCENE`` and sim.numerics.fastest_modes measure it. At 90 km/h the
#: shipped study scenes' limits are 1.65 ms (study_0.18 with its scaled axle inertia; 1.39 ms
#: with the axle's own) to 2.55 ms (study_cone_0.40), and each
#: scene ships a step inside its own limit whose half moves nothing it reports
#: (tests/sim/test_shipped_step.py; docs/validation/vehicle.md, "What bounds the step").
#:
#: * RK4: 2 ms, the largest shipped step (study_cone_0.40). It stops the steps at which the
#:   shipped scenes blow up (``python -m sim max-dt SCENE --duration 10``: first at 2-2.5 ms on
#:   study_0.18 with its axle's own inertia, at 3 ms on the other five); it does not make a
#:   step right: study_0.18 at 1.5 ms with its axle's own inertia runs "ok" with a growth rate
#:   16 % off.
#: * Euler (semi-implicit): the status never changed up to 1 ms; first change at 1.5 ms
#:   (study_0.18, study_0.40) or 2 ms. Bound 0.5 ms (2x margin). Euler is first order: its
#:   growth rates are 5-70 % off at 0.25 ms and match RK4 0.25 ms at 0.125 ms on the 0.05
#:   scenes only; it is for speed studies, not results.
MAX_DT_S = {"RK4": 2e-3, "Euler": 5e-4}
MAX_DT_NOTE = (" (larger steps blow up on the shipped study scenes; a scene's own limit: python -m "
               "sim max-dt, see sim/scenario.py MAX_DT_S)")


@dataclasses.dataclass
class Scenario:
    name: str
    options: Options
    profiles: str = "cone"
    conicity: float | None = 0.2
    table_path: str | None = None
    #: profiles = "files": wheel, rail (and right-hand) profile files and their settings
    wheel: str | None = None
    rail: str | None = None
    wheel_right: str | None = None
    rail_right: str | None = None
    inclination: float = 0.0
    gauge: float = own_profiles.DEFAULT_GAUGE
    flange_back: float = own_profiles.DEFAULT_FLANGE_BACK
    speed_kmh: float = 90.0
    y0_m: float = 0.003
    yaw0_rad: float = 0.0
    release: str = "vehicle"
    method: str = "fastsim"
    contact: str = "hertz"
    grid: tuple[int, int] = (20, 20)
    flexibility: str = "three"
    march: str = "projection"
    exact_ftol: float | None = None      # None: EXACT_FTOL_DEFAULT for method exact (exact_ftol_used)
    mu: float = 0.3
    duration_s: float = 10.0
    log_dt_s: float = 0.005
    v_lo_kmh: float = 40.0
    v_hi_kmh: float = 200.0
    tol_kmh: float = 2.0
    crit_duration_s: float = 6.0
    #: overrides of the vehicle's parameter file: sorted ("section.key", value) pairs
    params: tuple[tuple[str, float], ...] = ()
    source: str = ""
    #: (step, speed in km/h) the step was chosen for (None: the options' step at speed_kmh);
    #: :meth:`step_at` scales from it, so a speed lowered, raised and lowered again lands on
    #: the same step as lowered at once
    step_ref: tuple[float, float] | None = None

    @property
    def speed(self) -> float:
        return self.speed_kmh / 3.6

    def step_at(self, v_kmh: float) -> float:
        """The step for a run at ``v_kmh``: this scenario's step, scaled down in proportion
        below its speed. The fastest mode, a wheelset's spin against its longitudinal creep,
        has a rate ~ creep stiffness / (V Iyy) (sim/scenario.py, MAX_DT_S), so the step that is
        converged at the scenario's speed stays so at a lower one only scaled with V; above it
        the step is kept (the bounce mode does not depend on V)."""
        dt, v0 = self.step_ref or (self.options.timestep, self.speed_kmh)
        if 0.0 < v_kmh < v0:
            return dt * v_kmh / v0
        return dt

    def replace(self, **kw) -> "Scenario":
        """A copy with fields replaced; ``"params.<section>.<key>"`` keys override one vehicle
        parameter each (added to, or replacing, this scenario's overrides). A ``speed_kmh``
        without a ``timestep`` takes the step :meth:`step_at` gives (scaled down below the speed
        the step was chosen for); a ``timestep`` is chosen for the speed it comes with."""
        ov = {k[len(PARAMS_PREFIX):]: kw.pop(k) for k in list(kw) if k.startswith(PARAMS_PREFIX)}
        if ov:
            merged = dict(kw.pop("params", self.params))
            merged.update(ov)
            kw["params"] = tuple(sorted(merged.items()))
        v = kw.get("speed_kmh", self.speed_kmh)
        speed_ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if "timestep" in kw:
            t = kw["timestep"]
            if speed_ok and isinstance(t, (int, float)) and not isinstance(t, bool):
                kw["step_ref"] = (float(t), float(v))
        elif "speed_kmh" in kw and speed_ok:
            kw["step_ref"] = self.step_ref or (self.options.timestep, self.speed_kmh)
            kw["timestep"] = self.step_at(float(v))
        opts = {k: kw.pop(k) for k in list(kw) if k in {f.name for f in dataclasses.fields(Options)}}
        s = dataclasses.replace(self, **kw)
        if opts:
            s.options = dataclasses.replace(self.options, **opts)
        return s

    @property
    def exact_ftol_used(self) -> float:
        """TANG's force-step test (mu fn) that a run of this scene applies: ``exact_ftol``, or
        :data:`sim.coupling.layout.EXACT_FTOL_DEFAULT` where it is not set, for method "exact";
        0 (no such test) for the other methods."""
        if self.method != "exact":
            return 0.0
        from .coupling.layout import EXACT_FTOL_DEFAULT
        return EXACT_FTOL_DEFAULT if self.exact_ftol is None else self.exact_ftol

    def takes_fastsim_options(self) -> bool:
        """Whether FASTSIM's flexibility and march apply: method "fastsim" or "fastsim-elliptic"
        on the Hertzian contact."""
        return self.method in FASTSIM_OPTION_METHODS and self.contact == "hertz"

    def validate(self, *, dt_study: bool = False) -> "Scenario":
        """Check every field (ValueError naming the bad value and its range). ``dt_study``:
        allow any step MuJoCo accepts (up to 10 ms), for the studies that measure the step
        bound itself (sim.numerics); a run reached from a scenario file or the CLI never sets it."""
        check_name(self.name)
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        from wheelrail import check_grid
        try:
            self.grid = check_grid(self.grid, GRID_RANGE[0], GRID_RANGE[1])
        except ValueError as e:
            raise ValueError(f"run.{e} (the FASTSIM/exact grid per contact; a finer grid per "
                             f"contact costs ~mx my per force evaluation)") from None
        if self.release not in RELEASES:
            raise ValueError(f"release must be one of {RELEASES} (the whole vehicle offset by "
                             f"y0_m, or only its wheelsets), got {self.release!r}")
        if self.contact not in CONTACTS:
            raise ValueError(f"contact must be one of {CONTACTS}, got {self.contact!r}")
        if self.march not in MARCHES:
            raise ValueError(f"march must be one of {MARCHES} (FASTSIM's slip march: Kalker's radial "
                             f"projection, or the second-order march), got {self.march!r}")
        if self.flexibility not in FLEXIBILITIES:
            raise ValueError(f"flexibility must be one of {FLEXIBILITIES} (FASTSIM: three "
                             f"flexibilities L1, L2, L3, eq. 8, or a single one), got {self.flexibility!r}")
        from .coupling.layout import check_exact_ftol
        if self.exact_ftol is not None:
            try:
                self.exact_ftol = check_exact_ftol(self.exact_ftol)
            except ValueError as e:
                raise ValueError(f"run.{e}") from None
        if self.exact_ftol is not None and self.exact_ftol > 0.0 and self.method != "exact":
            raise ValueError(f"run.exact_ftol = {self.exact_ftol!r} applies to method 'exact' only, "
                             f"got method {self.method!r}")
        for key, default in (("march", "projection"), ("flexibility", "three")):
            v = getattr(self, key)
            if v != default and not self.takes_fastsim_options():
                raise ValueError(f"{key} = {v!r} applies to method 'fastsim' or 'fastsim-elliptic' "
                                 f"with contact 'hertz' only (the other methods and the gap "
                                 f"methods' strips fix their own), got method {self.method!r}, "
                                 f"contact {self.contact!r}")
        if self.options.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {self.options.integrator!r}: "
                             "MuJoCo's implicit integrators never include callback forces in their "
                             "implicit part, and the creep and Hertz forces all come from the callback")
        dt, dtmax = self.options.timestep, MAX_DT_S[self.options.integrator]
        if not dt_study and not (0.0 < dt <= dtmax * (1 + 1e-9)):
            raise ValueError(f"dt = {dt!r} s is outside the allowed range (0, {dtmax:g}] s for "
                             f"{self.options.integrator} with explicit creep forces{MAX_DT_NOTE}")
        if self.contact != "hertz":
            if self.method not in ("fastsim", "none"):
                raise ValueError(f"contact {self.contact!r} gives the tangential forces by its own "
                                 f"FASTSIM strips: method must be 'fastsim' or 'none', got {self.method!r}")
            if self.profiles != "study" or self.conicity is None or not any(
                    abs(self.conicity - c) < 1e-9 for c in (0.18, 0.4)):
                raise ValueError(f"contact {self.contact!r} needs the profiles' gaps: track.profiles = "
                                 f"'study' with conicity 0.18 or 0.4, got {self.profiles!r}, {self.conicity!r}")
        if self.profiles not in PROFILES:
            raise ValueError(f"track.profiles must be one of {PROFILES}, got {self.profiles!r}")
        if self.profiles == "files":
            self.profile_files().check("track.")
        else:
            given = [k for k in own_profiles.FILE_KEYS if getattr(self, k) is not None] + [
                k for k in ("inclination", "gauge", "flange_back")      # else silently unused
                if getattr(self, k) != getattr(Scenario, k)]
            if given:
                raise ValueError(f"track.{given[0]} = {getattr(self, given[0])!r} applies to profile "
                                 f"files only: it needs profiles = 'files', got {self.profiles!r}")
        if self.profiles in ("cone", "study") and not (self.conicity and 0 < self.conicity < 1):
            raise ValueError(f"track.conicity must be in (0, 1) for a cone scene, got {self.conicity!r}")
        if self.profiles == "table" and not self.table_path:
            raise ValueError("track.table (path of a ContactTable .npz) is needed when profiles = 'table'")
        for k, lo, hi, unit in (("speed_kmh", 0.0, 600.0, " km/h"), ("mu", *MU_RANGE, ""),
                                ("v_lo_kmh", 0.0, 600.0, " km/h"), ("v_hi_kmh", 0.0, 600.0, " km/h")):
            v = getattr(self, k)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{k} must be in [{lo:g}, {hi:g}]{unit}, got {v!r}")
        for k in ("duration_s", "crit_duration_s"):   # a run of no time has nothing to report
            v = getattr(self, k)
            if not (math.isfinite(v) and 0.0 < v <= 3600.0):
                raise ValueError(f"{k} must be in (0, 3600] s, got {v!r}")
        if not (self.v_lo_kmh < self.v_hi_kmh):
            raise ValueError(f"critical_speed.v_lo_kmh must be < v_hi_kmh, got {self.v_lo_kmh!r} "
                             f">= {self.v_hi_kmh!r} km/h")
        if not (math.isfinite(self.tol_kmh) and 0.0 < self.tol_kmh):
            raise ValueError(f"critical_speed.tol_kmh must be > 0 km/h, got {self.tol_kmh!r}")
        if not (abs(self.y0_m) < 0.05):
            raise ValueError(f"y0_m must be in (-0.05, 0.05) m, got {self.y0_m!r}")
        if not (abs(self.yaw0_rad) <= YAW0_MAX_RAD):
            raise ValueError(f"yaw0_rad must be in [-{YAW0_MAX_RAD:g}, {YAW0_MAX_RAD:g}] rad (the contact "
                             f"table's first-order yaw lead is validated up to 20 mrad), got {self.yaw0_rad!r}")
        if not (self.options.timestep <= self.log_dt_s <= max(self.duration_s, self.options.timestep)):
            raise ValueError(f"log_dt_s must be in [dt, duration], got {self.log_dt_s!r}")
        if self.method != "none" and self.speed_kmh <= 0:
            raise ValueError("speed_kmh must be > 0 for a creep-force method (use method = 'none' at rest)")
        _check_params(self.params)
        tc = self.vehicle_params()["friction"]["timescale"]      # the file's or the override
        if tc < 2.0 * self.options.timestep * (1 - 1e-9):
            raise ValueError(f"params: friction.timescale = {tc!r} s must be >= 2 dt = "
                             f"{2.0 * self.options.timestep:g} s (MuJoCo would silently raise it to 2 dt)")
        te = self.vehicle_params()["equality"]["timescale"]
        if self.options.suspension == "links" and te < 2.0 * self.options.timestep * (1 - 1e-9):
            raise ValueError(f"params: equality.timescale = {te!r} s (the link loops of suspension = "
                             f"'links') must be >= 2 dt = {2.0 * self.options.timestep:g} s: MuJoCo would "
                             f"silently raise it to 2 dt; run the links build with dt <= {0.5 * te:g} s")
        return self

    def vehicle_params(self) -> dict:
        """The vehicle's parameters (models/two_axle/params.toml) with this scenario's overrides."""
        p = load_params()
        for k, v in self.params:
            sec, key = k.split(".", 1)
            p[sec][key] = v if isinstance(v, str) else float(v)
        return p

    def table(self):
        """The contact table of this scene."""
        from wheelrail import tables
        if self.profiles == "cone":
            return tables.conical_table(self.conicity)
        if self.profiles == "study":
            key = (round(self.conicity, 6),)
            if key not in _STUDY_CACHE:
                from . import scenes
                _STUDY_CACHE[key] = scenes.study_scene(self.conicity)
            return _STUDY_CACHE[key]
        if self.profiles == "files":
            return own_profiles.table(self.profile_files())
        return tables.ContactTable.load(self.table_path)

    def profile_files(self) -> own_profiles.ProfileFiles:
        """profiles = "files": the files and settings of [track] (sim/own_profiles.py)."""
        return own_profiles.ProfileFiles(self.wheel, self.rail, self.wheel_right, self.rail_right,
                                         self.inclination, self.gauge, self.flange_back)

    def gap_table(self, table=None):
        """The gap table (wheelrail.nonhertz.table) of a non-Hertzian contact, None for Hertz."""
        if self.contact == "hertz":
            return None
        from . import scenes
        key = (round(self.conicity, 6), self.contact)
        if key not in _GAP_CACHE:
            _GAP_CACHE[key] = scenes.study_gap_table(self.conicity, table or self.table(), self.contact)
        return _GAP_CACHE[key]


#: FASTSIM / exact grid per contact (mx, my): wheelrail.creep_forces' own range
GRID_RANGE = (2, 4096)


def check_name(name) -> str:
    """A scenario's name names its output folder and files: a plain file name only."""
    import re
    if (not isinstance(name, str) or not name or name in (".", "..")
            or not re.fullmatch(r"[A-Za-z0-9._=+-][A-Za-z0-9._=+ -]*", name) or len(name) > 200):
        raise ValueError(f"meta.name must be a plain file name (letters, digits, '._=+-' and "
                         f"spaces, no '/' or '..', at most 200 characters), got {name!r}")
    return name


#: [track] keys of profiles = "files"
TRACK_FILE_KEYS = (*own_profiles.FILE_KEYS, "inclination", "gauge", "flange_back")

PARAMS_PREFIX = "params."
#: parameter-file sections a scenario may not override: [track]'s r0 and l0 must match the
#: contact table the scene's profiles give (the table carries its own r0)
_FIXED_SECTIONS = ("track",)
_CHOICE_SECTIONS = ("hanger", "leaf_spring")    # sections whose text parameters name a choice


def _check_params(params) -> None:
    """Each override names a number of the parameter file and keeps its default's sign (the
    parameters are physical magnitudes: lengths, masses, stiffnesses, ...)."""
    if not isinstance(params, tuple):
        raise ValueError(f"params must be a tuple of ('section.key', value) pairs, got {params!r}")
    if not params:
        return
    base = load_params()

    def numeric(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool)

    valid = sorted(n for n, t in base.items() if isinstance(t, dict) and n not in _FIXED_SECTIONS
                   and any(numeric(x) for x in t.values()))
    for item in params:
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise ValueError(f"params must hold ('section.key', value) pairs, got {item!r}")
        k, v = item
        sec, _, key = k.partition(".")
        if sec in _FIXED_SECTIONS:
            raise ValueError(f"params: [{sec}] cannot be overridden: the wheel radius and contact "
                             f"spacing come with the profiles' contact table (valid sections: {valid})")
        if sec not in valid:
            raise ValueError(f"params: unknown section {sec!r} in {k!r} (valid: {valid})")
        nums = sorted(n for n, x in base[sec].items() if numeric(x))
        if isinstance(base[sec].get(key), str) and sec in _CHOICE_SECTIONS and isinstance(v, str):
            base[sec][key] = v           # a named choice (e.g. friction_model): check_params checks it
            continue
        if key not in nums:
            raise ValueError(f"params: {k!r} is not a numeric parameter of [{sec}] (valid: {nums})")
        try:
            finite = numeric(v) and math.isfinite(v)
        except OverflowError:          # an int beyond float range
            finite = False
        if not finite:
            raise ValueError(f"params: {k} must be a finite number, got {v!r}")
        d = base[sec][key]
        ok, rng = ((v > 0, "> 0") if d > 0 else (v < 0, "< 0") if d < 0 else (v >= 0, ">= 0"))
        if not ok:
            raise ValueError(f"params: {k} must be {rng} like its default {d!r}, got {v!r}")
        base[sec][key] = float(v)
    try:
        check_params(base)             # relations between them (e.g. a link longer than its clearance)
    except ValueError as e:
        raise ValueError(f"params: {e}") from None
    ranges = param_ranges()
    for k, v in params:
        sec, _, key = k.partition(".")
        lo, hi = ranges.get(sec, {}).get(key, (-math.inf, math.inf))
        if isinstance(v, str):
            continue                   # a named choice, checked by check_params above
        if not lo <= v <= hi:
            raise ValueError(f"params: {k} = {v!r} is outside its physical range [{lo:g}, {hi:g}] "
                             f"(models/two_axle/{RANGES_FILE})")


RANGES_FILE = "param_ranges.toml"


def param_ranges() -> dict:
    """``{section: {key: (lo, hi)}}`` from models/two_axle/param_ranges.toml."""
    import models.two_axle as pkg
    path = pathlib.Path(pkg.__file__).resolve().parent / RANGES_FILE
    with open(path, "rb") as f:
        d = tomllib.load(f)
    out = {}
    for sec, tab in d.items():
        for key, r in tab.items():
            if not (isinstance(r, list) and len(r) == 2 and all(isinstance(x, (int, float)) for x in r)
                    and r[0] <= r[1]):
                raise ValueError(f"{path}: [{sec}] {key} must be [lowest, highest], got {r!r}")
            out.setdefault(sec, {})[key] = (float(r[0]), float(r[1]))
    return out


_STUDY_CACHE: dict = {}   # building a profile table takes a few seconds: once per process
_GAP_CACHE: dict = {}


def load(path: str | pathlib.Path) -> Scenario:
    """Read a scenario TOML; unknown keys are an error (a typo must not pass silently)."""
    path = pathlib.Path(path)
    with open(path, "rb") as f:
        d = tomllib.load(f)
    known = {"scene": {"vehicle", "spin", "spin_inertia_scale", "vertical", "wheelsets", "carbody",
                       "suspension", "link_friction", "spring_friction"},
             "track": {"profiles", "conicity", "table", *TRACK_FILE_KEYS},
             "run": {"speed_kmh", "y0_m", "yaw0_rad", "release", "method", "contact", "grid", "flexibility", "march", "mu",
                     "exact_ftol", "duration_s", "dt_s", "integrator", "log_dt_s"},
             "critical_speed": {"v_lo_kmh", "v_hi_kmh", "tol_kmh", "duration_s"},
             "meta": {"name", "description"}}
    params = []
    ptab = d.pop("params", {})
    if not isinstance(ptab, dict):
        raise ValueError(f"{path}: params must be tables [params.<section>] of the parameter file's "
                         f"sections, got params = {ptab!r}")
    for sec, tab in ptab.items():
        if not isinstance(tab, dict):
            raise ValueError(f"{path}: params.{sec} must be a table [params.{sec}] of the parameter "
                             f"file's section [{sec}], got {tab!r}")
        params += [(f"{sec}.{k}", v) for k, v in tab.items()]
    for sec, keys in d.items():
        if sec not in known:
            raise ValueError(f"{path}: unknown section [{sec}] (valid: {sorted([*known, 'params'])})")
        bad = set(keys) - known[sec]
        if bad:
            raise ValueError(f"{path}: unknown keys {sorted(bad)} in [{sec}] (valid: {sorted(known[sec])})")
    sc, tr, rn, cs = (d.get(k, {}) for k in ("scene", "track", "run", "critical_speed"))

    def num(sec, dct, key, default):
        v = dct.get(key, default)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{path}: [{sec}] {key} must be a number, got {v!r}")
        return float(v)

    def text(sec, dct, key, default):
        v = dct.get(key, default)
        if not isinstance(v, str):
            raise ValueError(f"{path}: [{sec}] {key} must be a string, got {v!r}")
        return v

    def flag(sec, dct, key, default):
        v = dct.get(key, default)
        if not isinstance(v, bool):
            raise ValueError(f"{path}: [{sec}] {key} must be true or false, got {v!r}")
        return v

    grid = rn.get("grid", (20, 20))
    if (not isinstance(grid, (list, tuple)) or len(grid) != 2
            or not all(isinstance(g, int) and not isinstance(g, bool) for g in grid)):
        raise ValueError(f"{path}: [run] grid must be a pair of integers [mx, my], got {grid!r}")
    try:
        opts = Options(vehicle=text("scene", sc, "vehicle", "two_axle"), spin=text("scene", sc, "spin", "free"),
                       spin_inertia_scale=num("scene", sc, "spin_inertia_scale", 1.0),
                       vertical=text("scene", sc, "vertical", "elastic"),
                       wheelsets=text("scene", sc, "wheelsets", "free"),
                       carbody=text("scene", sc, "carbody", "rigid"),
                       suspension=text("scene", sc, "suspension", "elements"),
                       link_friction=flag("scene", sc, "link_friction", True),
                       spring_friction=flag("scene", sc, "spring_friction", True),
                       timestep=num("run", rn, "dt_s", 2.5e-4), integrator=text("run", rn, "integrator", "RK4"))
    except ValueError as e:
        if str(e).startswith(str(path)):
            raise
        raise ValueError(f"{path}: {e}") from None
    table = tr.get("table")
    if table is not None:
        table = str((path.parent / text("track", tr, "table", "")).resolve())
    files = {k: str((path.parent / text("track", tr, k, "")).resolve()) for k in own_profiles.FILE_KEYS if k in tr}
    profiles = text("track", tr, "profiles", "files" if files else "cone")
    misplaced = sorted(k for k in TRACK_FILE_KEYS if k in tr) if profiles != "files" else []
    if misplaced:
        raise ValueError(f"{path}: [track] {', '.join(misplaced)}: keys of profile files, which "
                         f"need profiles = 'files' (or no profiles key) and a wheel and a rail, got "
                         f"profiles = {profiles!r}")
    if profiles == "files":
        other = sorted(k for k in ("table", "conicity") if k in tr)
        if other:
            raise ValueError(f"{path}: [track] {', '.join(other)}: not for profile files (their "
                             f"table is built from wheel and rail, and its conicity follows from them)")
    settings = {k: num("track", tr, k, getattr(Scenario, k)) for k in ("inclination", "gauge", "flange_back")}
    s = Scenario(name=text("meta", d.get("meta", {}), "name", path.stem), options=opts,
                 profiles=profiles, conicity=num("track", tr, "conicity", None),
                 table_path=table, **files, **settings, speed_kmh=num("run", rn, "speed_kmh", 90.0),
                 y0_m=num("run", rn, "y0_m", 0.003), yaw0_rad=num("run", rn, "yaw0_rad", 0.0),
                 release=text("run", rn, "release", "vehicle"),
                 method=text("run", rn, "method", "fastsim"), contact=text("run", rn, "contact", "hertz"),
                 grid=tuple(grid), flexibility=text("run", rn, "flexibility", "three"),
                 march=text("run", rn, "march", "projection"),
                 exact_ftol=num("run", rn, "exact_ftol", None),
                 mu=num("run", rn, "mu", 0.3), duration_s=num("run", rn, "duration_s", 10.0),
                 log_dt_s=num("run", rn, "log_dt_s", 0.005),
                 v_lo_kmh=num("critical_speed", cs, "v_lo_kmh", 40.0),
                 v_hi_kmh=num("critical_speed", cs, "v_hi_kmh", 200.0),
                 tol_kmh=num("critical_speed", cs, "tol_kmh", 2.0),
                 crit_duration_s=num("critical_speed", cs, "duration_s", 6.0),
                 params=tuple(sorted(params)), source=str(path))
    try:
        return s.validate()
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
