"""Wheel-rail coupling: a numba ``@cfunc`` installed as MuJoCo's passive-force callback.

For every wheelset and every contact point (left/right wheel, tread/flange) the callback

1. reads the wheelset's pose and velocity from ``qpos``/``qvel`` (free joint: world linear
   velocity, body-frame angular velocity; optional spin hinge);
2. interpolates the contact table (:mod:`wheelrail.tables`) at the wheelset's lateral
   displacement ``y`` and forms the normal penetration of the actual (z, roll) against the
   rigid-contact pose (:func:`wheelrail.kernels.penetration`); where a slot's two
   bracketing nodes belong to different branches (a contact jump) the nearer node's point is
   taken about its own node's pose, and the point of the other branch, which the table's two
   slots then hide, is added as a third contact per wheel when it overlaps
   (:func:`sim.coupling.kernel._hidden_node`);
3. gives the normal force from Hertz (exact power law ``fn = fn_ref (delta/delta_ref)^1.5``,
   ``delta_ref`` and the semi-axes from :func:`wheelrail.kernels.hertz_ab` at
   ``fn_ref``) with Hunt-Crossley damping ``fn = fk (1 + chi d(delta)/dt)``, clipped at 0 (lift);
4. computes the creepages from the wheel's material velocity at the contact point in the
   contact frame (docs/conventions.md): ``xi = v.x / V``, ``eta = v.y / V``, ``phi = w.n / V``;
5. asks the scene's method (any of wheelrail.kernels.CREEP_METHODS but "none") for
   ``(fx, fy, mz)`` and adds ``J^T F`` into ``qfrc_passive``.

The package's modules: :mod:`~sim.coupling.layout` (the ``mjData.userdata`` slots and blocks,
their sizes and readers), :mod:`~sim.coupling.pack` (filling it for a model and scene),
:mod:`~sim.coupling.kernel` (the physics above), :mod:`~sim.coupling.callback` (the cfuncs, the
``mjData`` pointer offsets, installation; imported on first use: :func:`load_callback`).

Nothing per model is compiled in: every parameter (joint addresses, speed, method, friction,
the contact table) lives in ``mjData.userdata``, so the cached cfunc is reused across
processes and models.

The callback is process-global: use :func:`installed` (a context manager) to install and
uninstall it. It writes the per-contact diagnostics (a, b, fn, creepages, forces) of its last
evaluation into ``userdata``'s output block; the dynamics never read them (RK4 calls the
callback four times a step). :func:`evaluate` runs the same kernel from Python for logging.
Its one state: with method "exact" each contact's solver workspace (last pressure, tractions,
Anderson pairs) in ``userdata``, the start of the next solve of that contact (warm start,
:func:`pack`'s ``exact_warm``). It changes no physics -- every solve returns the discrete
solution to the solver's tolerance from any start. The runner's log solves warm from it, as
the next step's first stage would, and hands that stage its forces (the memo, :func:`pack`);
:func:`evaluate` solves cold and does not touch it.

A creep-force method that returns a non-finite force (the exact solver returns NaN when it
does not converge) never reaches the dynamics: that contact gets no tangential force, its
outputs ``fx, fy, mz`` are NaN, and a sticky counter with the first failure's inputs is kept
in the header (:func:`failure`); ``sim.runner`` stops the run as "diverged" with the reason.
"""
from __future__ import annotations

import hashlib
import pathlib

import numba


def _cache_dir(source: pathlib.Path) -> pathlib.Path | None:
    """Where numba caches the kernels of ``source`` (None: a numba whose layout is unknown)."""
    if not numba.config.CACHE_DIR:
        return source.parent / "__pycache__"
    try:
        from numba.core.caching import UserProvidedCacheLocator
        return pathlib.Path(numba.config.CACHE_DIR) / \
            UserProvidedCacheLocator.get_suitable_cache_subpath(str(source))
    except Exception:  # pragma: no cover - another numba: its own cache handling applies
        return None


def _invalidate_stale_cache() -> None:
    """Drop the numba cache of this package, and of the kernels that call it or the suspension
    elements (sim.series, sim.stepping, sim.element_loop), when a kernel they call has changed.

    numba's cache key is the caller's own source file: a cached kernel keeps the machine code
    of the callees it was compiled with (table lookup, Hertz, Kalker, FASTSIM, exact). The
    cache is stamped with a hash of every callee's source and deleted when the hash differs,
    before numba loads any of it (which it does on the package's first compile).
    """
    import wheelrail
    here = pathlib.Path(__file__).resolve().parent
    root = pathlib.Path(wheelrail.__file__).resolve().parent
    files = sorted(here.glob("*.py")) + [here.parent / "suspension.py", here.parent / "series.py",
                                         here.parent / "stepping.py", here.parent / "element_loop.py",
                                         here.parent / "_rotation.py"] + sorted(
        [*root.glob("_*_kernels.py"), root / "kernels.py", *root.glob("exact/_*.py"),
         *root.glob("exact/influence.py"), *root.glob("exact_table/_*.py"),
         *root.glob("nonhertz/_kernels.py"), *root.glob("nonhertz/_common.py"),
         *root.glob("nonhertz/table.py")])
    h = hashlib.sha256()
    for f in files:
        h.update(f.read_bytes())
    caches = [(_cache_dir(here / "kernel.py"), "*.nb[ic]"),
              (_cache_dir(here.parent / "series.py"), "series.*.nb[ic]"),
              (_cache_dir(here.parent / "stepping.py"), "stepping.*.nb[ic]"),
              (_cache_dir(here.parent / "element_loop.py"), "element_loop.*.nb[ic]")]
    if any(c is None for c, _ in caches):
        return
    stamp = caches[0][0] / "coupling.kernels.sha256"
    digest = h.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        for cache, pattern in caches:
            for f in cache.glob(pattern):
                f.unlink()
        caches[0][0].mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # read-only tree: numba then falls back to its own cache handling
        pass


_invalidate_stale_cache()

from .kernel import evaluate, kernel  # noqa: E402
from .layout import *  # noqa: E402,F401,F403
from .layout import (CONTACTS, METHODS, _xws, failure, fallbacks, hidden_edge_hits,  # noqa: E402,F401
                     hidden_outputs, outputs, suspension_outputs, userdata_size, xws_len)
from .pack import hertz_reference, pack, pack_suspension_only  # noqa: E402,F401

#: names of :mod:`sim.coupling.callback` this package gives on first access
_CALLBACK_NAMES = ("_passive_cb", "_act_dyn_cb", "_KNOWN_OFFSETS", "OFF_QPOS", "OFF_QVEL",
                   "OFF_QFRC", "OFF_UD", "OFF_ACT", "OFF_ACT_DOT", "WARNINGS")


def load_callback():
    """Import :mod:`sim.coupling.callback`: check the ``mjData`` pointer offsets and compile
    (or load from numba's cache) the cfuncs. :func:`installed` does it on first use; call it
    before timing a run so that compilation stays out of the timing."""
    from . import callback
    return callback


def installed():
    """Install the wheel-rail callback for the duration of a ``with`` block (process-global)."""
    return load_callback().installed()


def __getattr__(name):
    if name in _CALLBACK_NAMES:
        return getattr(load_callback(), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
