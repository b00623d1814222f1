"""One public entry for tangential creep forces: :func:`creep_forces`.

Methods plug in by name through :func:`register_method`; callers never change when a method is
added. Conventions (axes, signs, units) are fixed in ``docs/conventions.md``: forces are those of
the rail on the wheel, in Kalker's contact frame, and in the linear limit
``fx = -G a b C11 xi`` (Kalker's linear theory, eq. 5 of the reference study).

Methods with a friction bound ("saturating": FASTSIM, exact) reach full sliding at creepages of
order ``mu fn / (G a b)`` (about 1e-2); beyond it their forces depend on the direction of the
rigid slip only, ``(xi - phi y, eta + phi x)``, i.e. they are unchanged when ``xi``, ``eta`` and
``phi`` are scaled by one factor. Creepages whose slip scale ``max(|xi|, |eta|, |phi| max(a, b))``
exceeds :data:`SLIP_SCALE_MAX` are scaled down to it by that common factor before the method
runs (recorded in ``extra["creepage_scale"]``), so that huge creepages give the full-sliding
forces instead of an overflow. A method whose forces still come out non-finite raises.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import dataclasses
import math

import numpy as np

from . import _checks

#: Default materials: steel on steel.
E_STEEL = 2.1e11
NU_STEEL = 0.28


@dataclass(frozen=True)
class CreepInput:
    """Validated inputs of one contact, SI units (phi in 1/m)."""

    a: float
    b: float
    fn: float
    xi: float
    eta: float
    phi: float
    mu: float
    E: float
    nu: float

    @property
    def G(self) -> float:
        """Combined shear modulus of two equal materials, G = E / (2 (1 + nu))."""
        return self.E / (2.0 * (1.0 + self.nu))


@dataclass
class CreepResult:
    """Result of a tangential contact computation (rail on wheel, contact frame, SI units).

    ``fx, fy`` in N, ``mz`` in N·m. Methods that discretise the patch also give element centres
    ``x, y`` (m), tractions ``px, py`` (Pa), pressure ``pn`` (Pa) and the boolean map
    ``adhesion`` (True where the element sticks), all arrays of one shape; ``iterations`` and
    ``residual`` where the method iterates.
    """

    fx: float
    fy: float
    mz: float
    method: str
    inputs: CreepInput
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    px: np.ndarray | None = None
    py: np.ndarray | None = None
    pn: np.ndarray | None = None
    adhesion: np.ndarray | None = None
    iterations: int | None = None
    residual: float | None = None
    extra: dict = field(default_factory=dict)

    @property
    def slip_fraction(self) -> float | None:
        """Share of the loaded area that slips (None for methods without a map)."""
        if self.adhesion is None:
            return None
        loaded = self.pn > 0 if self.pn is not None else np.ones_like(self.adhesion, dtype=bool)
        n = int(np.count_nonzero(loaded))
        return float(np.count_nonzero(loaded & ~self.adhesion)) / n if n else 0.0


#: method name -> callable(inp: CreepInput, grid: tuple[int, int], **options) -> CreepResult
_METHODS: dict[str, Callable[..., CreepResult]] = {}
_METHOD_DOC: dict[str, str] = {}
_SATURATING: set[str] = set()
#: method name -> batch(a, b, fn, xi, eta, phi, mu, G, nu, grid, shape, **options) -> (n, 3)
#: totals over flat float64 arrays of validated, slip-scaled contacts (the array form of
#: creep_forces); ``shape`` is the broadcast shape, for naming a bad element's index
_BATCH: dict[str, Callable[..., np.ndarray]] = {}

#: Largest slip scale passed to a saturating method (module doc). 1e6 is 1e8 times the
#: full-sliding creepage of wheel-rail contacts: the elastic part of the slip, which is what
#: the scaling drops, is then below 1e-8 of the rigid slip (tests/wheelrail/test_creep_api.py
#: shows the forces at 1e5 and 1e6 agree to 1e-9 of mu fn).
SLIP_SCALE_MAX = 1e6


def register_method(name: str, func: Callable[..., CreepResult], doc: str = "", *,
                    saturates: bool = False, batch: Callable[..., np.ndarray] | None = None) -> None:
    """Make ``func`` available as ``creep_forces(..., method=name)``; ``saturates``: its forces
    are bounded by friction (module doc: huge creepages are scaled for it); ``batch``: the
    method's array form (:data:`_BATCH`; without it array calls loop over ``func`` in Python)."""
    _METHODS[name] = func
    _METHOD_DOC[name] = doc
    (_SATURATING.add if saturates else _SATURATING.discard)(name)
    if batch is None:
        _BATCH.pop(name, None)
    else:
        _BATCH[name] = batch


def slip_scale(a, b, xi, eta, phi):
    """Factor (<= 1, array or scalar) that brings the slip scale of the creepages down to
    :data:`SLIP_SCALE_MAX` (module doc)."""
    s = np.maximum(np.maximum(np.abs(xi), np.abs(eta)), np.abs(phi) * np.maximum(a, b))
    return np.where(s > SLIP_SCALE_MAX, SLIP_SCALE_MAX / np.maximum(s, SLIP_SCALE_MAX), 1.0)


def methods() -> dict[str, str]:
    """Registered method names with a one-line description each: the built-in methods in the
    order of :data:`wheelrail.kernels.CREEP_METHODS`, then others in registration order."""
    _load_builtin()
    from . import kernels

    order = [m.name for m in kernels.CREEP_METHODS if m.name in _METHOD_DOC]
    return {n: _METHOD_DOC[n] for n in order + [n for n in _METHOD_DOC if n not in order]}


#: largest contact semi-axis (m): the half-space theory of every method needs the patch small
#: against the bodies' radii (wheel 0.3-0.6 m, rail head 0.08-0.3 m; wheel-rail patches have
#: semi-axes of 1-15 mm); the bound also catches semi-axes given in mm
SEMI_AXIS_MAX = 0.1


def validate_inputs(a, b, fn, xi, eta, phi, mu, E, nu) -> CreepInput:
    """Check one contact's inputs; raise ValueError naming the bad argument and its range."""
    return CreepInput(
        a=_checks.in_range("a", a, 0.0, SEMI_AXIS_MAX, lo_open=True, unit="m"),
        b=_checks.in_range("b", b, 0.0, SEMI_AXIS_MAX, lo_open=True, unit="m"),
        fn=_checks.nonnegative("fn", fn, "N"),
        xi=_checks.finite("xi", xi),
        eta=_checks.finite("eta", eta),
        phi=_checks.finite("phi", phi),
        mu=_checks.nonnegative("mu", mu),
        E=_checks.positive("E", E, "Pa"),
        nu=_checks.in_range("nu", nu, 0.0, 0.5),
    )


def creep_forces(a, b, fn, xi, eta, phi, *, mu, E=E_STEEL, nu=NU_STEEL, method="fastsim",
                 grid=(20, 20), **options) -> CreepResult:
    """Tangential creep forces of one elliptic contact.

    Parameters (SI): semi-axes ``a`` (rolling direction) and ``b`` (m), normal force ``fn`` (N),
    creepages ``xi``, ``eta`` (-), spin ``phi`` (1/m), friction coefficient ``mu``, Young's
    modulus ``E`` (Pa) and Poisson's ratio ``nu`` of both bodies; ``method`` one of
    :func:`methods`; ``grid=(mx, my)`` for discretising methods. Returns a :class:`CreepResult`.

    Arrays in, arrays out: ``a, b, fn, xi, eta, phi, mu`` may be numpy arrays (or sequences)
    broadcast to one shape; ``fx, fy, mz`` of the result are then arrays of that shape (no maps)
    and ``inputs`` holds the broadcast inputs. The contacts run in one nopython loop over the
    method's totals kernel; a bad element raises naming its value, index and valid range.
    """
    _load_builtin()
    if method not in _METHODS:
        raise ValueError(f"method must be one of {sorted(_METHODS)}, got {method!r}")
    if _any_array(a, b, fn, xi, eta, phi, mu):
        return _creep_forces_arrays(a, b, fn, xi, eta, phi, mu, E, nu, method, grid, options)
    inp = validate_inputs(a, b, fn, xi, eta, phi, mu, E, nu)
    g = _checks.grid(grid)
    k = float(slip_scale(inp.a, inp.b, inp.xi, inp.eta, inp.phi)) if method in _SATURATING else 1.0
    run = inp if k == 1.0 else dataclasses.replace(inp, xi=inp.xi * k, eta=inp.eta * k, phi=inp.phi * k)
    res = _METHODS[method](run, g, **options)
    if not all(math.isfinite(v) for v in (res.fx, res.fy, res.mz)):
        raise ValueError(f"method {method!r} gave non-finite forces (fx, fy, mz) = ({res.fx}, "
                         f"{res.fy}, {res.mz}) for xi = {inp.xi!r}, eta = {inp.eta!r}, phi = "
                         f"{inp.phi!r} 1/m: creepages beyond its arithmetic range"
                         + ("" if method in _SATURATING else " (it has no friction bound)"))
    if k != 1.0:
        res.inputs = inp
        res.extra["creepage_scale"] = k
    return res


_ARRAY_ARGS = ("a", "b", "fn", "xi", "eta", "phi", "mu")


def _any_array(*values) -> bool:
    """True if any value has a dimension (Python and numpy floats and ints checked cheaply)."""
    for v in values:
        if not isinstance(v, (float, int)) and np.ndim(v) > 0:
            return True
    return False


def _creep_forces_arrays(a, b, fn, xi, eta, phi, mu, E, nu, method, grid, options) -> CreepResult:
    """The array form of :func:`creep_forces` (its docstring)."""
    try:
        arrs = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (a, b, fn, xi, eta,
                                                                               phi, mu)))
    except ValueError:
        shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in zip(_ARRAY_ARGS, (a, b, fn, xi, eta,
                                                                            phi, mu)))
        raise ValueError(f"a, b, fn, xi, eta, phi, mu must broadcast to one shape, got {shapes}") from None
    shape = arrs[0].shape
    flat = [np.array(v, dtype=np.float64).ravel() for v in arrs]      # own, writeable copies
    for (nm, lo, hi, lo_open, unit), v in zip(
            (("a", 0.0, SEMI_AXIS_MAX, True, "m"), ("b", 0.0, SEMI_AXIS_MAX, True, "m"),
             ("fn", 0.0, None, False, "N"), ("xi", None, None, False, ""),
             ("eta", None, None, False, ""), ("phi", None, None, False, "1/m"),
             ("mu", 0.0, None, False, "")), flat):
        _checks.array_in_range(nm, v, shape, lo, hi, lo_open=lo_open, unit=unit)
    one = validate_inputs(1e-3, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, E, nu)     # E, nu
    g = _checks.grid(grid)
    a_, b_, fn_, xi_, eta_, phi_, mu_ = flat
    extra = {}
    if method in _SATURATING:
        k = slip_scale(a_, b_, xi_, eta_, phi_)
        if np.any(k != 1.0):
            xi_, eta_, phi_ = xi_ * k, eta_ * k, phi_ * k
            extra["creepage_scale"] = k.reshape(shape)
    if method in _BATCH:
        out = _BATCH[method](a_, b_, fn_, xi_, eta_, phi_, mu_, one.G, one.nu, g, shape, **options)
    else:                               # a method without an array form: one call per contact
        out = np.empty((a_.size, 3))
        for i in range(a_.size):
            r = _METHODS[method](validate_inputs(a_[i], b_[i], fn_[i], xi_[i], eta_[i], phi_[i],
                                                 mu_[i], E, nu), g, **options)
            out[i] = r.fx, r.fy, r.mz
    bad = ~np.isfinite(out).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        where = tuple(int(j) for j in np.unravel_index(i, shape))
        raise ValueError(f"method {method!r} gave non-finite forces (fx, fy, mz) = "
                         f"{tuple(float(v) for v in out[i])} at index {where} (xi = "
                         f"{float(flat[3][i])!r}, eta = {float(flat[4][i])!r}, phi = "
                         f"{float(flat[5][i])!r} 1/m)"
                         + ("" if method in _SATURATING else ": creepages beyond its arithmetic "
                            "range (it has no friction bound)"))
    inp = CreepInput(*arrs, E=one.E, nu=one.nu)
    return CreepResult(out[:, 0].reshape(shape), out[:, 1].reshape(shape),
                       out[:, 2].reshape(shape), method, inp, extra=extra)


_loaded = False


def _load_builtin() -> None:
    """Import the modules that register the built-in methods (:data:`wheelrail.kernels.
    CREEP_METHODS`; lazily, to keep import cheap)."""
    global _loaded
    if _loaded:
        return
    _loaded = True
    import importlib

    from . import kernels

    mods = [m.module for m in kernels.CREEP_METHODS if m.module]
    for mod in dict.fromkeys(mods):
        importlib.import_module(f"{__package__}.{mod}")
