"""The numba ``@cfunc`` callbacks MuJoCo calls, and their installation (:func:`installed`).

The only compiled-in constants are the byte offsets of six pointers inside ``mjData``
(qpos, qvel, qfrc_passive, userdata, act, act_dot); they are fixed for a MuJoCo version, checked at
import against :data:`_KNOWN_OFFSETS` by reading exactly those words of a fresh mjData, and
found by matching known array addresses when the check fails. Importing this module compiles
(or loads from numba's cache) the two cfuncs; :mod:`sim.coupling` imports it on first use.
"""
from __future__ import annotations

import contextlib
import ctypes

import mujoco
import numpy as np
from numba import carray, cfunc, types
from numba.extending import intrinsic

from .. import suspension as _susp
from .kernel import kernel, memo_take
from .layout import H_LEN, H_MAGIC, H_NA, H_NQ, H_NV, H_NWS, H_OFF_SUSP, HEADER, MAGIC

#: byte offsets of (qpos, qvel, qfrc_passive, userdata, act, act_dot) pointers in mjData, MuJoCo 4.0.1.
_KNOWN_OFFSETS = {"4.0.1": (160688, 160696, 161360, 160808, 160704, 160800)}
_FIELDS = ("qpos", "qvel", "qfrc_passive", "userdata", "act", "act_dot")


def _probe_offsets() -> tuple[int, ...]:
    """The pointer offsets, found by matching the arrays' addresses in two fresh mjData."""
    xmls = ['<mujoco><size nuserdata="5"/><worldbody><body><freejoint/><geom size=".1"/></body>'
            '<body><joint name="j0"/><geom size=".1"/></body></worldbody>'
            '<actuator><general joint="j0" dyntype="user"/></actuator></mujoco>',
            '<mujoco><size nuserdata="7"/><worldbody><body mocap="true"><geom size=".1"/></body>'
            '<body><joint name="j" type="hinge"/><geom size=".1"/></body></worldbody>'
            '<actuator><general joint="j" dyntype="filter"/></actuator></mujoco>']
    found = []
    for x in xmls:
        m = mujoco.MjModel.from_xml_string(x)
        d = mujoco.MjData(m)
        base = d._address
        words = np.ctypeslib.as_array((ctypes.c_uint64 * 40000).from_address(base))
        r = {}
        for name in _FIELDS:
            a = getattr(d, name).ctypes.data
            r[name] = set((np.nonzero(words == a)[0] * 8).tolist())
        found.append(r)
    both = {k: found[0][k] & found[1][k] for k in found[0]}
    qvel = both["qvel"]
    if len(qvel) != 1:
        raise RuntimeError(f"cannot locate mjData.qvel uniquely: {qvel}")
    qv = qvel.pop()
    if qv - 8 not in both["qpos"]:
        raise RuntimeError("mjData.qpos is not the field before qvel; MuJoCo layout changed")
    out = []
    for k in _FIELDS[2:]:
        if len(both[k]) != 1:
            raise RuntimeError(f"cannot locate mjData.{k} uniquely: {both[k]}")
        out.append(both[k].pop())
    return (qv - 8, qv, *out)


def _verify_offsets(offs) -> bool:
    """Check known offsets by reading exactly those words of a fresh mjData (reading past the
    struct, as the full probe does, can fault in some processes, e.g. Dask workers)."""
    m = mujoco.MjModel.from_xml_string('<mujoco><size nuserdata="3"/><worldbody><body><joint name="j"/>'
                                       '<geom size=".1"/></body></worldbody><actuator>'
                                       '<general joint="j" dyntype="user"/></actuator></mujoco>')
    d = mujoco.MjData(m)
    got = [ctypes.c_uint64.from_address(d._address + o).value for o in offs]
    want = [getattr(d, n).ctypes.data for n in _FIELDS]
    return got == want


_OFFS = _KNOWN_OFFSETS.get(mujoco.__version__)
if _OFFS is None or not _verify_offsets(_OFFS):
    _OFFS = _probe_offsets()
if _KNOWN_OFFSETS.get(mujoco.__version__) != _OFFS:
    raise RuntimeError(
        f"mjData pointer offsets {_OFFS} for MuJoCo {mujoco.__version__} differ from the compiled-in "
        f"ones {_KNOWN_OFFSETS}; add this version to sim.coupling.callback._KNOWN_OFFSETS")
OFF_QPOS, OFF_QVEL, OFF_QFRC, OFF_UD, OFF_ACT, OFF_ACT_DOT = _KNOWN_OFFSETS["4.0.1"]
_NWORDS = max(_KNOWN_OFFSETS["4.0.1"]) // 8 + 1      # the words of mjData the callbacks read


@intrinsic
def _f64_ptr(typingctx, addr):
    """int64 address -> float64* (numba intrinsic)."""
    sig = types.CPointer(types.float64)(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.float64)))
    return sig, codegen


@cfunc(types.void(types.voidptr, types.voidptr), cache=True)
def _passive_cb(m, d):
    words = carray(d, (_NWORDS,), dtype=np.int64)
    udp = _f64_ptr(words[OFF_UD // 8])
    head = carray(udp, (HEADER,))
    if head[H_MAGIC] != MAGIC:
        return
    ud = carray(udp, (int(head[H_LEN]),))
    qpos = carray(_f64_ptr(words[OFF_QPOS // 8]), (int(ud[H_NQ]),))
    qvel = carray(_f64_ptr(words[OFF_QVEL // 8]), (int(ud[H_NV]),))
    qfrc = carray(_f64_ptr(words[OFF_QFRC // 8]), (int(ud[H_NV]),))
    na = int(ud[H_NA])
    act = carray(_f64_ptr(words[OFF_ACT // 8]), (max(na, 1),))
    if memo_take(qpos, qvel, act, na, qfrc, ud):
        return                      # the runner's log evaluated this very state (kernel.memo_store)
    if ud[H_NWS] > 0:
        kernel(qpos, qvel, qfrc, ud, True)
    so = int(ud[H_OFF_SUSP])
    if so > 0:
        _susp.kernel(qpos, qvel, qfrc, act, ud, so)


@cfunc(types.float64(types.voidptr, types.voidptr, types.int32), cache=True)
def _act_dyn_cb(m, d, i):
    """The rates of the friction-element states the passive callback wrote (sim.suspension).

    One actuator holds every state: with one state MuJoCo takes the returned rate, with more it
    calls once and the callback writes ``act_dot`` itself (MuJoCo's user dynamics, actnum > 1).
    A data whose userdata is not packed (no header, or no suspension block) gets rate 0: the
    returned one, or for several states the zeros MuJoCo 4.0.1 puts in ``act_dot`` before it
    calls the callback.
    """
    words = carray(d, (_NWORDS,), dtype=np.int64)
    udp = _f64_ptr(words[OFF_UD // 8])
    head = carray(udp, (HEADER,))
    if head[H_MAGIC] != MAGIC or head[H_OFF_SUSP] <= 0.0:
        return 0.0
    ud = carray(udp, (int(head[H_LEN]),))
    na = int(ud[H_NA])
    r0 = int(ud[int(ud[H_OFF_SUSP]) + _susp.S_RATE])
    if na == 1:
        return ud[r0]
    act_dot = carray(_f64_ptr(words[OFF_ACT_DOT // 8]), (na,))
    for k in range(na):
        act_dot[k] = ud[r0 + k]
    return 0.0


_INSTALLED = False
WARNINGS: list[str] = []     # MuJoCo warnings raised while the callback was installed


@contextlib.contextmanager
def installed():
    """Install the wheel-rail callback for the duration of a ``with`` block (process-global)."""
    global _INSTALLED
    if _INSTALLED:
        raise RuntimeError("the wheel-rail passive callback is already installed in this process")
    mujoco.set_mjcb_passive(_passive_cb.ctypes)
    mujoco.set_mjcb_act_dyn(_act_dyn_cb.ctypes)
    # MuJoCo's warnings (e.g. a bad acceleration when a run blows up) would go to stdout and a
    # MUJOCO_LOG.TXT in the working directory; the runs report them through their status.
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(WARNINGS.append)
    _INSTALLED = True
    try:
        yield
    finally:
        mujoco.set_mjcb_passive(None)
        mujoco.set_mjcb_act_dyn(None)
        mujoco.set_mju_user_warning(previous)
        _INSTALLED = False
