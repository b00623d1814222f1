"""The coupling's ``mjData.userdata`` layout: header slots, block sizes, and views of the blocks.

Every parameter of the callback lives in ``userdata`` (nothing per model is compiled in):

- header ``ud[0:HEADER]``, slots ``H_*``;
- per wheelset ``ud[WS_BASE + w WS_LEN:]``: qpos address, dof address, spin dof address (-1:
  spin prescribed), prescribed spin rate;
- from ``DATA_BASE`` the blocks whose offsets the header holds (``H_OFF_*``): the contact
  table's fields and poses, Hertz at ``fn_ref`` per node, the outputs ``out[w, s, k, field]``
  and ``hid[w, s, field]``, a scratch block for the interpolated table, FASTSIM's workspace,
  the memo of the log's evaluation, the gap table (a non-Hertzian contact), the exact solver's
  workspaces and the suspension elements' block.

:mod:`sim.coupling.pack` fills it; the readers below give its diagnostics.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .. import suspension as _susp
from wheelrail.creep import NU_STEEL
from wheelrail.kernels import CONTACT_IDS, LANE_ROWS, METHOD_IDS, NFIELD, NPOSE
from wheelrail.kernels import TOTALS_MEMORY as _XMEM
from wheelrail.kernels import workspace_shape as _xshape

#: creep-force method name -> id (the table: wheelrail.kernels.CREEP_METHODS)
METHODS = METHOD_IDS
#: normal-contact model name -> id ([run] contact; the table: wheelrail.kernels.CONTACT_IDS)
CONTACTS = CONTACT_IDS
#: FASTSIM's slip marches ([run] march; wheelrail.fastsim's option march), name -> H_MARCH
MARCHES = {"projection": 0, "second-order": 1}

MAGIC = 20241.0
H_MAGIC, H_NWS, H_METHOD, H_V, H_MU, H_G, H_NU, H_MX, H_MY, H_CHI, H_FNREF = range(11)
H_N, H_Y0, H_DY, H_R0, H_OFF_DATA, H_OFF_POSE, H_OFF_OUT, H_FLEX, H_STATUS, H_ESTAR = range(11, 21)
H_VMIN, H_OFF_SCR, H_LEN, H_NCALL = 21, 22, 23, 24
H_FAIL = 25            # sticky count of non-finite creep forces (e.g. exact solver not converged)
H_NQ, H_NV = 26, 27
H_OFF_HZ = 28          # Hertz at fn_ref per table node: hz[s, k, (a, b, delta), i]
H_FAIL_CALL = 29       # value of H_NCALL at the first failure
H_OFF_HID = 30         # hidden-point outputs hid[w, s, field] (see kernel._hidden_node)
H_HWIN = 31            # nodes searched each side for a hidden point (0: off)
H_FAIL_INFO = 32       # first failure: wheelset, side, point, a, b, fn, xi, eta, phi
H_CONTACT = 41         # CONTACTS id
H_OFF_NH = 42          # gap table (wheelrail.nonhertz.table): gaps, scal, emap raveled
H_NH_NE = 43           # its number of entries
H_NH_M = 44            # samples per entry
H_NH_FALLBACK = 45     # sticky count of contact evaluations where the gap method failed
                       # (interpenetration beyond the sampled gap): Hertz + FASTSIM used there
H_OFF_XWS = 46         # method "exact": offset of the per-contact solver workspaces (0: none)
H_XWARM = 47           # 1: the exact solver warm-starts each contact from its last solution
H_HID_EDGE = 48        # sticky count of evaluations whose hidden point lay on the search window's
                       # last node (its load may be cut off there: widen hidden_window)
H_OFF_SUSP = 49        # the suspension force elements' block (sim.suspension; 0: none)
H_NA = 50              # mjData.act's length (the friction elements' states)
H_OFF_HNX = 51         # per table node the hidden-point search's candidate nodes (kernel.hidden_candidates),
                       # then the cosine and sine of each node's contact angle (kernel.node_cos_sin)
H_OFF_XTAB = 52        # method "exact-table": the tabulated exact theory (xtab_block; 0: none)
H_MARCH = 53           # FASTSIM's slip march: 0 Kalker's radial projection, 1 second order
H_OFF_MEMO = 54        # the log's evaluation kept for the next step's first stage (memo_block; 0: none)
H_OFF_LANES = 55       # FASTSIM's workspace (wheelrail.kernels.fastsim_totals_ws): LANE_ROWS x my
H_XFTOL = 56           # method "exact": TANG's force-step stopping test, in mu fn (0: off)
#: largest H_XFTOL (sim.coupling.pack's exact_ftol): the test bounds the force change of one
#: TANG step; its force error stays below a tenth of the 20x20 grid's own (BENCHMARKS.md)
EXACT_FTOL_MAX = 1e-3
#: a scene's H_XFTOL when its [run] exact_ftol is not set (sim.scenario.Scenario.exact_ftol_used):
#: solves' force errors at 20x20 at most 1.6e-5 mu fn on the bench's cases and 6.4e-5 on the
#: study scenes' replayed calls (BENCHMARKS.md: exact theory's stopping tests; vehicle simulation,
#: the replay), some 300 times below the 20x20 grid's own error (0.022 mu fn, exact.md, against
#: the other methods); every study scene's growth rate, frequency and end amplitude within the
#: shipped-step criterion of the max-step test's (make validate:
#: test_force_step_test_moves_no_reported_result)
EXACT_FTOL_DEFAULT = 1e-4


def check_exact_ftol(exact_ftol) -> float:
    """``exact_ftol`` as a float; ValueError naming the value and the range outside it."""
    if not (0.0 <= exact_ftol <= EXACT_FTOL_MAX):
        raise ValueError(f"exact_ftol must be in [0, {EXACT_FTOL_MAX}] (TANG's force-step test "
                         f"in mu fn; 0: off), got {exact_ftol!r}")
    return float(exact_ftol)
FAIL_FIELDS = ("wheelset", "side", "point", "a", "b", "fn", "xi", "eta", "phi")
HEADER = 57
WS_BASE = HEADER          # per wheelset: qadr, dadr, spin_dadr (-1: prescribed), omega_presc
WS_LEN = 8
MAX_WS = 2
DATA_BASE = WS_BASE + MAX_WS * WS_LEN
# per-contact outputs out[w, s, k, field]
OUT_FIELDS = ("a", "b", "fn", "xi", "eta", "phi", "fx", "fy", "mz", "gamma", "r", "yr", "delta",
              "px", "py", "pz")
NOUT = len(OUT_FIELDS)
O_A, O_B, O_FN, O_XI, O_ETA, O_PHI, O_FX, O_FY, O_MZ, O_GAMMA, O_R, O_YR, O_DELTA, O_PX, O_PY, O_PZ = range(NOUT)
NSCR = 2 * 2 * NFIELD + NPOSE
#: exact-solver workspaces: per wheelset and side the table's two points and the hidden point
XWS_SLOTS = MAX_WS * 2 * 3
#: the memo of the log's evaluation (H_OFF_MEMO): a valid flag, then qpos, qvel, act and the
#: generalized forces, each in MEMO_DOF slots (a model with more has no memo), and the speed
MEMO_DOF = 128
MEMO_LEN = 2 + 4 * MEMO_DOF


def xtab_block(nu: float) -> np.ndarray:
    """Method "exact-table"'s userdata block: the shapes of ``coef`` (5) and ``ccoef`` (2) and
    the length of ``meta``, then ``coef``, ``ccoef`` and ``meta`` raveled
    (:meth:`wheelrail.exact_table.ExactTable.arrays`; the table for ``nu``, ValueError naming
    ``nu`` where there is none)."""
    from wheelrail import exact_table
    coef, ccoef, meta = exact_table.load(nu=nu).arrays()
    head = np.zeros(XTAB_HEAD)
    head[:5] = coef.shape
    head[5:7] = ccoef.shape
    head[7] = meta.size
    return np.concatenate([head, coef.ravel(), ccoef.ravel(), meta.ravel()])


#: leading slots of :func:`xtab_block` (the arrays' shapes)
XTAB_HEAD = 8


@njit(cache=True)
def xws_len(mx, my):
    """Doubles of one contact's exact-solver workspace: pn, px, py (mx my each) and the
    solver's workspace laid out as wheelrail.kernels.workspace_shape says (Anderson
    pairs, Gram matrix, counters as int64, predictor/slip/spectra rows W)."""
    m, n2, wrows, nstate = _xshape(mx, my, _XMEM)
    return 3 * mx * my + 2 * m * n2 + m * m + wrows * n2 + nstate


@njit(cache=True)
def _xws(ud, slot, mx, my):
    """Views ``(pn, px, py, DX, DF, Mt, state, W)`` of contact slot ``slot``'s workspace."""
    n = mx * my
    m, n2, wrows, nstate = _xshape(mx, my, _XMEM)
    o = int(ud[H_OFF_XWS]) + slot * xws_len(mx, my)
    pn = ud[o:o + n].reshape((mx, my))
    o += n
    px = ud[o:o + n].reshape((mx, my))
    o += n
    py = ud[o:o + n].reshape((mx, my))
    o += n
    DX = ud[o:o + m * n2].reshape((m, n2))
    o += m * n2
    DF = ud[o:o + m * n2].reshape((m, n2))
    o += m * n2
    Mt = ud[o:o + m * m].reshape((m, m))
    o += m * m
    W = ud[o:o + wrows * n2].reshape((wrows, n2))
    o += wrows * n2
    state = ud[o:o + nstate].view(np.int64)
    return pn, px, py, DX, DF, Mt, state, W


def userdata_size(n_table: int, gap_table=None, *, method: str | None = None,
                  grid=(20, 20), nu: float = NU_STEEL) -> int:
    """userdata length for a contact table of ``n_table`` nodes (plus a gap table, if any; plus
    FASTSIM's workspace on ``grid``; plus the exact solver's per-contact workspaces for
    ``method="exact"`` on ``grid``, or the
    tabulated exact theory for ``nu`` with ``method="exact-table"``; plus room for
    the suspension elements' block, :data:`sim.suspension.MAX_BLOCK`)."""
    xws = XWS_SLOTS * xws_len(int(grid[0]), int(grid[1])) if method == "exact" else 0
    if method == "exact-table":
        xws = xtab_block(nu).size
    return (_susp.MAX_BLOCK + DATA_BASE + 4 * NFIELD * n_table + NPOSE * n_table + 4 * 3 * n_table + 16 * n_table + MAX_WS * 4 * NOUT
            + MAX_WS * 2 * NOUT + NSCR + LANE_ROWS * int(grid[1]) + MEMO_LEN
            + (0 if gap_table is None else gap_table.size) + xws)


# ---- readers of a packed userdata ----------------------------------------------------------
def outputs(ud: np.ndarray) -> np.ndarray:
    """View ``out[w, s, k, field]`` (fields :data:`OUT_FIELDS`) of a packed userdata."""
    o = int(ud[H_OFF_OUT])
    return ud[o:o + MAX_WS * 4 * NOUT].reshape((MAX_WS, 2, 2, NOUT))


def hidden_outputs(ud: np.ndarray) -> np.ndarray:
    """View ``hid[w, s, field]``: the hidden third contact point per wheel (zeros if none)."""
    o = int(ud[H_OFF_HID])
    return ud[o:o + MAX_WS * 2 * NOUT].reshape((MAX_WS, 2, NOUT))


def suspension_outputs(ud: np.ndarray) -> np.ndarray | None:
    """View ``out[point, field]`` (:data:`sim.suspension.OUT_FIELDS`) of the last evaluation, or
    None for a model without suspension elements."""
    off = int(ud[H_OFF_SUSP])
    return _susp.outputs(ud, off) if off > 0 else None


def hidden_edge_hits(ud: np.ndarray) -> int:
    """Callback evaluations (since the last pack) whose hidden point lay on the last node of the
    ``hidden_window`` search (:func:`sim.coupling.kernel._hidden_node`): 0 means the window held
    every hidden point that carried load; more means its load may have been cut off at the
    window's edge."""
    return int(ud[H_HID_EDGE])


def fallbacks(ud: np.ndarray) -> int:
    """Contact evaluations since ``pack`` where the gap method found no patch within the sampled
    gap and Hertz (+ FASTSIM) was used instead (0 with Hertz contact)."""
    return int(ud[H_NH_FALLBACK])


def failure(ud: np.ndarray) -> dict | None:
    """The first non-finite creep force since ``pack`` (None if there was none).

    ``{"count", "call", "method", "wheelset", "side", "point", "a", "b", "fn", "xi", "eta",
    "phi"}``: ``count`` contact evaluations failed in all, the first at callback call number
    ``call`` (``H_NCALL``), with these inputs. The kernel applied no tangential force there.
    """
    if ud[H_FAIL] <= 0.0:
        return None
    r = {"count": int(ud[H_FAIL]), "call": int(ud[H_FAIL_CALL]),
         "method": {v: k for k, v in METHODS.items()}[int(ud[H_METHOD])]}
    for j, f in enumerate(FAIL_FIELDS):
        v = float(ud[H_FAIL_INFO + j])
        r[f] = int(v) if j < 3 else v
    return r
