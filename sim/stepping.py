"""The runner's inner loop compiled: MuJoCo's steps and the logged samples between them.

:func:`advance` logs a sample (:func:`sim.series.log_sample`), steps MuJoCo to the next one and
goes on while the samples are quiet (nothing flagged: no health bit, no wheelset outside its
table, no failure or status in the coupling's header, no bad acceleration), so that the Python
loop of :func:`sim.runner.simulate` runs once per chunk of samples instead of once per sample.
It calls ``mj_step`` through its address in MuJoCo's shared library, with the model and data
addresses the bindings give (``MjModel._address``, ``MjData._address``): the same library, the
same installed callbacks, the same arithmetic as ``mujoco.mj_step``.

Two words of ``mjData`` are read by offset: ``time`` and the bad-acceleration warning's count.
They are fixed for a MuJoCo version, checked against a fresh ``mjData`` on first use
(:func:`available`); where they do not match, where the library is not found, or where its
installed passive callback is not the coupling's (:func:`same_library`: a second copy of the
library would step without the wheel-rail forces), the runner keeps its Python loop.

The loop releases the GIL (other threads, e.g. a Dask worker's event loop, run meanwhile; MuJoCo's
Python warning handler takes it back) and hands back at least every :data:`STEP_BUDGET` steps,
so that Ctrl-C is as prompt as in the Python loop. One difference remains: a MuJoCo error
(``mju_error``, which these models, without contacts and with fixed memory, do not raise) ends
the process with MuJoCo's message instead of raising ``mujoco.FatalError``.
"""
from __future__ import annotations

import ctypes
import functools
import os

import mujoco
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from . import coupling
from .series import dummy_log_args, log_sample

#: byte offsets in mjData of ``time`` and of ``warning[mjWARN_BADQACC].number`` (MuJoCo 4.0.1)
_KNOWN_OFFSETS = {"4.0.1": (160648, 160308)}
#: steps after which the compiled loop hands back at its next sample (:func:`chunk`)
STEP_BUDGET = 200


@intrinsic
def _step(typingctx, fn, m, d):
    """Call the C function ``void fn(mjModel*, mjData*)`` at address ``fn`` (numba intrinsic)."""
    sig = types.void(types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], vp), builder.inttoptr(args[2], vp)])
        return context.get_dummy_value()
    return sig, codegen


@intrinsic
def _load_f64(typingctx, addr):
    """The float64 at address ``addr`` (numba intrinsic)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        p = builder.inttoptr(args[0], ir.DoubleType().as_pointer())
        return builder.load(p)
    return sig, codegen


@intrinsic
def _load_i32(typingctx, addr):
    """The int32 at address ``addr``, widened to int64 (numba intrinsic)."""
    sig = types.int64(types.int64)

    def codegen(context, builder, signature, args):
        p = builder.inttoptr(args[0], ir.IntType(32).as_pointer())
        return builder.sext(builder.load(p), ir.IntType(64))
    return sig, codegen


@functools.cache
def _library():
    """MuJoCo's shared library beside the bindings, through ctypes (None: not found)."""
    path = os.path.join(os.path.dirname(mujoco.__file__), f"libmujoco.so.{mujoco.__version__}")
    return ctypes.CDLL(path) if os.path.exists(path) else None


def _library_step() -> int:
    """Address of ``mj_step`` in the MuJoCo library the bindings loaded (0: not found)."""
    lib = _library()
    return 0 if lib is None else int(ctypes.cast(lib.mj_step, ctypes.c_void_p).value or 0)


def same_library(passive_cb: int) -> bool:
    """Whether the library's installed passive callback is ``passive_cb`` (an address): the
    library this module calls is then the one the bindings installed the coupling in."""
    lib = _library()
    return lib is not None and passive_cb != 0 and \
        ctypes.c_void_p.in_dll(lib, "mjcb_passive").value == passive_cb


def chunk(every: int, single_steps: bool, n_max: int) -> int:
    """Samples per call of :func:`advance`: at most ``n_max``, and as many as fit in
    :data:`STEP_BUDGET` steps (at least one); one for the single steps of method "exact", whose
    steps are costly."""
    return 1 if single_steps else max(1, min(n_max, STEP_BUDGET // max(every, 1)))


@functools.cache
def available() -> bool:
    """Whether :func:`advance` can run here: the library found, the two offsets checked by
    writing through the bindings and reading exactly those words of a fresh mjData."""
    offs = _KNOWN_OFFSETS.get(mujoco.__version__)
    if offs is None or _library_step() == 0:
        return False
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='.1'/>"
                                       "</body></worldbody></mujoco>")
    d = mujoco.MjData(m)
    d.time = 1234.5678
    d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number = 987654
    return (ctypes.c_double.from_address(d._address + offs[0]).value == 1234.5678
            and ctypes.c_int32.from_address(d._address + offs[1]).value == 987654)


def addresses(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """The addresses :func:`advance` takes, as int64: ``mj_step``, the model, the data, the
    data's time and its bad-acceleration count."""
    t_off, w_off = _KNOWN_OFFSETS[mujoco.__version__]
    return np.array([_library_step(), m._address, d._address, d._address + t_off,
                     d._address + w_off], dtype=np.int64)


@njit(cache=True, nogil=True)
def advance(adr, done, every, single_steps, i, nlog, n_max, t_start, V, qpos, qvel, act, xpos,
            xquat, ud, ws_qadr, car_qadr, vx_adr, mu, vmax, fn_max, scalars, contact, mus, cpos,
            hidden, body_pos, body_quat, lifted):
    """Log sample ``i``; while it is quiet, not the last (``nlog``) and fewer than ``n_max`` were
    logged, take ``every`` steps and log the next. ``single_steps``: stop stepping as soon as the
    coupling reports a failure (method "exact"). ``done[0]`` holds the count of samples logged
    (``i + 1`` of the last one) as it goes, for a caller interrupted before the return. Returns
    ``(i, n_out, health, quiet)`` of the last sample logged; the caller judges it
    (:func:`sim.runner.simulate`)."""
    n = 0
    while True:
        t = _load_f64(adr[3])
        n_out, health = log_sample(i, t - t_start, V * t, qpos, qvel, act, xpos, xquat, ud, ws_qadr,
                                   car_qadr, vx_adr, mu, vmax, fn_max, scalars, contact, mus, cpos,
                                   hidden, body_pos, body_quat, lifted)
        n += 1
        done[0] = i + 1
        quiet = (health == 0 and n_out == 0 and ud[coupling.H_FAIL] <= 0.0
                 and ud[coupling.H_STATUS] <= 0.0 and _load_i32(adr[4]) == 0)
        if not quiet or i + 1 >= nlog or n >= n_max:
            return i, n_out, health, quiet
        for _ in range(every):
            _step(adr[0], adr[1], adr[2])
            if single_steps and ud[coupling.H_FAIL] > 0.0:
                break
        i += 1


def warm_up() -> None:
    """Compile (or load from numba's cache) :func:`advance` outside a run's timing: one sample
    of nothing, no step (the addresses of the time and warning words point at a zero array)."""
    z = np.zeros(2)
    adr = np.array([0, 0, 0, z.ctypes.data, z.ctypes.data], dtype=np.int64)
    advance(adr, np.zeros(1, dtype=np.int64), 1, False, 0, 1, 1, 0.0, 0.0, *dummy_log_args())
