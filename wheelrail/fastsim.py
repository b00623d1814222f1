"""FASTSIM: Kalker's fast algorithm for the simplified theory (methods ``"fastsim"``,
``"fastsim-elliptic"`` and ``"fastsim-modified"``).

J.J. Kalker, "A fast algorithm for the simplified theory of rolling contact", Vehicle System
Dynamics 11 (1982) 1-13; eq. 6-9 of the reference study. ``"fastsim"`` uses Kalker's
parabolic traction bound (eq. 9), ``"fastsim-elliptic"`` the Hertzian (elliptic) bound of the
reference study's Fig. 4. Option ``flexibility="three"`` (default; L1, L2, L3 of eq. 8),
``"single"`` (one weighted L) or ``"blended"`` (the three blended towards one combined value as
the creepage grows; Vollebregt & Voltr, VSD 61(1), 2023). ``"fastsim-modified"`` is the
elliptic bound with the blended flexibilities, the FASTSIM variant CONTACT's user guide
recommends (its "modified Fastsim" with slope reduction k0 = 1, i.e. none), with our
second-order slip march. Option ``march`` of the others: ``"projection"`` (default: Kalker's
radial projection in every slipping element, first order in the element size there; the
simulation's) or ``"second-order"`` (docs/validation/contact.md). Discretisation and its properties: :mod:`wheelrail._fastsim_kernels`.

Known property of the three-flexibility variant: the traction of a slipping element is the
trial traction projected radially onto the bound, and the trial grows along
``(xi/L1 - phi y/L3, eta/L2 + phi x/L3)``, so in full slip the force points along
``-(xi/L1, eta/L2)`` rather than exactly against the rigid slip ``(xi, eta)`` (a few degrees for
usual a/b, since C11 != C22). With ``flexibility="single"`` the saturated force is exactly
opposite to the rigid slip, as Coulomb's law requires; in return the single L matches the
linear theory only for one creepage component at a time. Both are tested.
"""
from __future__ import annotations

import numpy as np

from . import _checks
from . import _fastsim_kernels as _k
from .creep import E_STEEL, NU_STEEL, SEMI_AXIS_MAX, CreepInput, CreepResult, register_method, slip_scale, validate_inputs
from .kalker import AB_RANGE, check_ratio_array

_FLEX = {"three": 0, "single": 1, "blended": 2}
_BOUND = {"parabolic": 0, "elliptic": 1}
_MARCH = {"projection": 0, "second-order": 1}


def map_arrays(mx: int, my: int):
    """Output arrays of a FASTSIM map over an mx x my grid: x, y, px, py, pn, adhesion."""
    return tuple(np.empty((mx, my)) for _ in range(5)) + (np.empty((mx, my), dtype=np.bool_),)


def _flex_code(flexibility) -> int:
    if flexibility not in _FLEX:
        raise ValueError(f"flexibility must be one of {sorted(_FLEX)}, got {flexibility!r}")
    return _FLEX[flexibility]


def _march_code(march) -> int:
    if march not in _MARCH:
        raise ValueError(f"march must be one of {sorted(_MARCH)}, got {march!r}")
    return _MARCH[march]


def fastsim(inp: CreepInput, grid=(20, 20), *, bound="parabolic", flexibility="three",
            totals_only=False, march="projection") -> CreepResult:
    """FASTSIM on a validated input; returns forces and, unless ``totals_only``, the maps.
    ``march``: ``"projection"`` (Kalker's radial projection in slip, the default) or
    ``"second-order"`` (:func:`wheelrail._fastsim_kernels._advance`)."""
    mx, my = _checks.grid(grid)
    mc = _march_code(march)
    if bound not in _BOUND:
        raise ValueError(f"bound must be one of {sorted(_BOUND)}, got {bound!r}")
    _checks.in_range("a/b", inp.a / inp.b, *AB_RANGE)
    fl = _flex_code(flexibility)
    bd = _BOUND[bound]
    name = "fastsim" if bd == 0 else ("fastsim-modified" if fl == 2 else "fastsim-elliptic")
    args = (inp.a, inp.b, inp.fn, inp.xi, inp.eta, inp.phi, inp.mu, inp.G, inp.nu, mx, my, bd, fl)
    if totals_only:
        fx, fy, mz = _k.fastsim_totals(*args) if mc == 0 else _k.fastsim_totals_march(*args, mc)
        return CreepResult(float(fx), float(fy), float(mz), name, inp)
    xc, yc, px, py, pn, stick = map_arrays(mx, my)
    fx, fy, mz = _k.fastsim_map_m(*args, mc, xc, yc, px, py, pn, stick)
    return CreepResult(float(fx), float(fy), float(mz), name, inp, x=xc, y=yc, px=px, py=py,
                       pn=pn, adhesion=stick, extra={"bound": bound, "flexibility": flexibility,
                                                     "march": march})


def fastsim_batch(a, b, fn, xi, eta, phi, *, mu, E=E_STEEL, nu=NU_STEEL, grid=(20, 20),
                  bound="parabolic", flexibility="three") -> np.ndarray:
    """Totals for many contacts at once: arrays (broadcast together) in, array (n, 3) of
    (fx, fy, mz) out. Validates every case first; the loop runs in numba."""
    arrs = np.broadcast_arrays(*(_checks.finite_array(nm, v) for nm, v in
                                 (("a", a), ("b", b), ("fn", fn), ("xi", xi), ("eta", eta),
                                  ("phi", phi), ("mu", mu))))
    a_, b_, fn_, xi_, eta_, phi_, mu_ = (np.ascontiguousarray(x, dtype=np.float64).ravel() for x in arrs)
    for nm, v in (("a", a_), ("b", b_)):
        bad = (v <= 0) | (v > SEMI_AXIS_MAX)
        if np.any(bad):
            raise ValueError(f"{nm} must be in (0.0, {SEMI_AXIS_MAX}] m, got {v[bad][0]!r}")
    for nm, v in (("fn", fn_), ("mu", mu_)):
        if np.any(v < 0):
            raise ValueError(f"{nm} must be >= 0, got {v[v < 0][0]!r}")
    r = a_ / b_
    if np.any((r < AB_RANGE[0]) | (r > AB_RANGE[1])):
        bad = r[(r < AB_RANGE[0]) | (r > AB_RANGE[1])][0]
        raise ValueError(f"a/b must be in [{AB_RANGE[0]:g}, {AB_RANGE[1]:g}], got {bad!r}")
    one = validate_inputs(1e-3, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, E, nu)
    mx, my = _checks.grid(grid)
    if bound not in _BOUND:
        raise ValueError(f"bound must be one of {sorted(_BOUND)}, got {bound!r}")
    out = np.empty((a_.size, 3))
    k = slip_scale(a_, b_, xi_, eta_, phi_)       # huge creepages: full sliding (wheelrail.creep)
    xi_, eta_, phi_ = xi_ * k, eta_ * k, phi_ * k
    return _k.fastsim_batch(a_, b_, fn_, xi_, eta_, phi_, mu_, one.G, one.nu, mx, my,
                            _BOUND[bound], _flex_code(flexibility), out)


_OPTIONS = ("flexibility", "march", "totals_only")


def _method_options(name, options):
    bad = sorted(set(options) - set(_OPTIONS))
    if bad:
        raise ValueError(f"method {name!r} takes options {list(_OPTIONS)}, got {bad}")
    return options


def _parabolic(inp, grid, **options):
    return fastsim(inp, grid, bound="parabolic", **_method_options("fastsim", options))


def _elliptic(inp, grid, **options):
    return fastsim(inp, grid, bound="elliptic", **_method_options("fastsim-elliptic", options))


def _fixed_flexibility(options):
    if "flexibility" in options or "march" in options:
        raise ValueError("method 'fastsim-modified' has its flexibilities (blended) and march "
                         "(second-order) fixed; use 'fastsim-elliptic' with flexibility=..., "
                         "march=... for others")


def _modified(inp, grid, **options):
    _fixed_flexibility(options)
    return fastsim(inp, grid, bound="elliptic", flexibility="blended", march="second-order",
                   **_method_options("fastsim-modified", options))


def _batch(bound, name, flexibility=None):
    def batch(a, b, fn, xi, eta, phi, mu, G, nu, grid, shape, **options):
        if flexibility is not None:
            _fixed_flexibility(options)
        options = _method_options(name, options)
        check_ratio_array(a, b, shape)
        fl = _flex_code(flexibility or options.get("flexibility", "three"))
        mc = _march_code("second-order" if flexibility else options.get("march", "projection"))
        mx, my = grid
        return _k.fastsim_batch(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, _BOUND[bound], fl,
                                np.empty((a.size, 3)), mc)
    return batch


register_method("fastsim", _parabolic,
                "FASTSIM (Kalker 1982), parabolic traction bound (eq. 9), flexibilities eq. 8",
                saturates=True, batch=_batch("parabolic", "fastsim"))
register_method("fastsim-elliptic", _elliptic,
                "FASTSIM with the Hertzian (elliptic) traction bound, flexibilities eq. 8",
                saturates=True, batch=_batch("elliptic", "fastsim-elliptic"))
register_method("fastsim-modified", _modified,
                "FASTSIM, elliptic bound, flexibilities blended towards one combined value as "
                "the creepage grows (Vollebregt & Voltr, VSD 61(1), 2023)",
                saturates=True, batch=_batch("elliptic", "fastsim-modified", "blended"))
