"""The workspace of the tangential solver kept between calls (warm starts): its layout, the
cached slip-kernel spectra, the multi-secant predictor and the small least-squares helpers of
the predictor and the Anderson acceleration (:func:`wheelrail.exact._tangential_kernels.
tang_steady_ws`)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._influence_kernels import _box_spectra
from ._ladder import ladder_len

#: entries of Bnear (component, k index, l index relative to the self element) that identify
#: the kernel tables of a cached box spectrum (they change with the element ratio and nu)
_KEY_OFFSETS = ((0, 0, 0), (2, 0, 0), (1, 1, 1), (0, -1, 0), (2, 0, 3), (0, 5, -7))
_NHDR = 16
#: the stored slip's kernel key (six Bnear entries and the scale cs) sits in W[_R_CACHE, _NHDR:_NHDR+7]
_NKEY = 8
#: solves kept for the predictor of :func:`tang_steady_ws` (a ring of three rows each)
PRED_SOLVES = 6
#: the predictor's acceptance: squared fit residual relative to the squared data change, and
#: the largest coefficient (chosen on the replayed RK4 loop: docs/validation/exact.md)
_PRED_RES = 0.05
_PRED_CMAX = 20.0
#: rows of the workspace ``W``: the predictor's ring, then the last converged solve's iterate
#: x and its product B x (its accepted tractions are the ring's newest solution), then the
#: cached box spectra; after TANG's ``WS_WROWS`` rows the element-ratio ladder of
#: :func:`wheelrail.exact._hertz_contact.exact_totals_ws` (:mod:`wheelrail.exact._ladder`)
_R_X = 3 * PRED_SOLVES
_R_BX = _R_X + 1
_R_CACHE = _R_X + 2
#: workspace sizes (:func:`workspace_shape`): int64 counters, TANG's rows of ``W``
WS_STATE = 9
WS_WROWS = _R_CACHE + 7


@njit(cache=True)
def workspace_shape(mx, my, memory):
    """``(m, n, wrows, nstate)``: :func:`new_workspace`'s arrays are DX, DF (m, n), Mt (m, m),
    state (nstate,) int64 and W (wrows, n), n = 2 mx my: TANG's :data:`WS_WROWS` rows and the
    ladder's (callers that keep the workspace in their own memory, e.g. the simulation's
    userdata, lay it out from this)."""
    n = 2 * mx * my
    return max(memory, 1), n, WS_WROWS + (ladder_len(mx, my) + n - 1) // n, WS_STATE


@njit(cache=True)
def ladder_of(W, mx, my):
    """The flat ladder rows of workspace ``W`` (:mod:`wheelrail.exact._ladder`), or an empty
    array when ``W`` has none (TANG's rows alone)."""
    need = ladder_len(mx, my)
    if W.shape[0] <= WS_WROWS or (W.shape[0] - WS_WROWS) * W.shape[1] < need:
        return np.empty(0)
    return W[WS_WROWS:].reshape((W.shape[0] - WS_WROWS) * W.shape[1])[:need]


@njit(cache=True)
def new_workspace(mx, my, memory, ladder=True):
    """Workspace ``(DX, DF, Mt, state, W)`` for :func:`tang_steady_ws` (Anderson pairs, their
    Gram matrix, counters, the last solves for the predictor and the stored slip, the cached
    box spectra) and, with ``ladder``, the element-ratio ladder's rows of
    :func:`wheelrail.exact._hertz_contact.exact_totals_ws` (without: TANG's rows alone)."""
    m, n, wrows, nstate = workspace_shape(mx, my, memory)
    if not ladder:
        wrows = WS_WROWS
    return (np.zeros((m, n)), np.zeros((m, n)), np.zeros((m, m)),
            np.zeros(nstate, dtype=np.int64), np.zeros((wrows, n)))


@njit(cache=True)
def _kernel_key(Bnear, cs, mx, my):
    """Six entries of ``Bnear`` and the compliance scale ``cs``: they identify the kernel (element
    ratio, nu, G) for which a stored slip ``B x`` or a cached spectrum was computed."""
    key = np.zeros(_NKEY)
    for t in range(len(_KEY_OFFSETS)):
        c, dk, dl = _KEY_OFFSETS[t]
        k = min(max(mx - 1 + dk, 0), 2 * mx - 2)
        l = min(max(my - 1 + dl, 0), 2 * my - 2)
        key[t] = Bnear[c, k, l]
    key[6] = cs
    return key


@njit(cache=True)
def _box_spectra_cached(Bnear, mx, my, i0, j0, nbx, nby, Mx, My, W):
    """:func:`_box_spectra`, kept in the workspace rows ``W[_R_CACHE:WS_WROWS]`` when they are
    large enough (header: box, FFT size and :func:`_kernel_key`; recomputed when any differs)."""
    data, same = box_cache(Bnear, mx, my, i0, j0, nbx, nby, Mx, My, W)
    if data.shape[0] == 0:
        return _box_spectra(Bnear, mx, my, nbx, nby, Mx, My)
    if not same:
        data[:, :, :] = _box_spectra(Bnear, mx, my, nbx, nby, Mx, My)
    return data


@njit(cache=True)
def box_cache(Bnear, mx, my, i0, j0, nbx, nby, Mx, My, W):
    """``(data, same)``: the box-spectra entry of ``W`` for kernel ``Bnear`` and this box, and
    whether it already holds them; when not, its header is set and the caller fills ``data``
    (complex (3, Mx, My // 2 + 1)). Empty ``data`` when the rows are too small."""
    K = My // 2 + 1
    off = _NHDR + _NKEY
    need = off + 2 * 3 * Mx * K
    rows = min(W.shape[0], WS_WROWS)
    if rows <= _R_CACHE or (rows - _R_CACHE) * W.shape[1] < need:
        return np.empty((0, 1, 1), dtype=np.complex128), False
    flat = W[_R_CACHE:rows].reshape((rows - _R_CACHE) * W.shape[1])
    hdr = np.empty(_NHDR)
    hdr[:] = 0.0
    hdr[0] = i0
    hdr[1] = j0
    hdr[2] = nbx
    hdr[3] = nby
    hdr[4] = Mx
    hdr[5] = My
    hdr[6] = 1.0
    hdr[7:7 + _NKEY] = _kernel_key(Bnear, 1.0, mx, my)
    same = True
    for t in range(_NHDR):
        if flat[t] != hdr[t]:
            same = False
    data = flat[off:need].view(np.complex128).reshape((3, Mx, K))
    if not same:
        flat[:_NHDR] = hdr
    return data, same


@njit(cache=True)
def _contact_list(inc):
    """Row and column indices of the contact elements and a checksum of the set (warm-start
    guard)."""
    mx, my = inc.shape
    n = 0
    for i in range(mx):
        for j in range(my):
            if inc[i, j]:
                n += 1
    ii = np.empty(n, dtype=np.int64)
    jj = np.empty(n, dtype=np.int64)
    t = 0
    chk = 0
    for i in range(mx):
        for j in range(my):
            if inc[i, j]:
                ii[t] = i
                jj[t] = j
                chk = (chk * 1000003 + i * my + j + 1) % 2147483647
                t += 1
    return ii, jj, chk


@njit(cache=True)
def _predict(W, dv, nc, nsol, head, ii, jj, px, py):
    """Multi-secant predictor of :func:`tang_steady_ws`: the new data ``dv`` (= (w / cs, g) on
    the contact elements) as the last solve's data plus a combination of the differences to
    the ``nsol - 1`` solves before it (least squares, modified Gram-Schmidt; a difference that
    is nearly a combination of the more recent ones is dropped); if that explains the change
    (squared residual <= ``_PRED_RES`` of its square, coefficients <= ``_PRED_CMAX`` in size)
    the same combination of the solutions is written to ``px, py`` (before the projection onto
    the bound). Returns whether it was. Each solve's data and solution enter divided by its
    :func:`_data_scale`, the result is scaled to the new data's: TANG is homogeneous of degree
    one (w and g scaled together by ``lambda``, the solution scaled by ``lambda``), so the scale
    of a change is predicted exactly and only the change of the normalised data is fitted
    (first order). New data that are the last solve's scaled, to rounding, give its solution
    scaled, without the fit's acceptance tests; at a fixed sum of the bound the fit is the
    unnormalised one. (A change of normal load at fixed creepage is not a pure scaling on the
    callback's grids, which follow a and b: g and the spin part of w grow as fn^(1/3), xi and
    eta stay.)"""
    n = 2 * nc
    nd = 3 * nc
    Dh = W[3 * head]
    Gh = W[3 * head + 1]
    # the problem is homogeneous of degree one in its data (w / cs, g): fit and combine the
    # solves normalised by their bound's sum (1 without a bound), rescale the result
    sh = _data_scale(Gh, nc)
    snew = _data_scale(dv[n:], nc)
    ish = 1.0 / sh
    isn = 1.0 / snew
    # the last solve's data normalised, and the new data's change from it
    hd = np.empty(nd)
    for t in range(n):
        hd[t] = Dh[t] * ish
    for t in range(nc):
        hd[n + t] = Gh[t] * ish
    r = np.empty(nd)
    for t in range(nd):
        r[t] = dv[t] * isn - hd[t]
    rr = _dot(r, r, nd)
    Sh = W[3 * head + 2]
    if snew != sh and rr <= 1e-20 * _dot(dv, dv, nd) / (snew * snew):
        # the last solve's data scaled (to rounding): its solution scaled (homogeneity)
        for t in range(nc):
            px[ii[t], jj[t]] = Sh[t] / sh * snew
            py[ii[t], jj[t]] = Sh[nc + t] / sh * snew
        return True
    if not (rr > 0.0 and math.isfinite(rr)):
        return False
    k = nsol - 1
    Q = np.empty((k, nd))
    R = np.zeros((k, k))
    rhs = np.zeros(k)
    slots = np.empty(k, dtype=np.int64)
    scl = np.empty(k)
    nk = 0
    for c in range(k):
        sl = (head - 1 - c) % PRED_SOLVES
        Dc = W[3 * sl]
        Gc = W[3 * sl + 1]
        sc = _data_scale(Gc, nc)
        isc = 1.0 / sc
        v = Q[nk]
        for t in range(n):
            v[t] = Dc[t] * isc - hd[t]
        for t in range(nc):
            v[n + t] = Gc[t] * isc - hd[n + t]
        n0 = math.sqrt(_dot(v, v, nd))
        for a_ in range(nk):
            h = _dot(Q[a_], v, nd)
            R[a_, nk] = h
            for t in range(nd):
                v[t] -= h * Q[a_, t]
        nv = math.sqrt(_dot(v, v, nd))
        if nv > 1e-3 * n0 and nv > 0.0:
            for t in range(nd):
                v[t] /= nv
            R[nk, nk] = nv
            rhs[nk] = _dot(v, r, nd)
            slots[nk] = sl
            scl[nk] = isc
            nk += 1
    if nk == 0:
        return False
    res = rr
    for a_ in range(nk):
        res -= rhs[a_] * rhs[a_]
    if not res <= _PRED_RES * rr:
        return False
    cf = np.zeros(nk)
    for a_ in range(nk - 1, -1, -1):
        v_ = rhs[a_]
        for b_ in range(a_ + 1, nk):
            v_ -= R[a_, b_] * cf[b_]
        cf[a_] = v_ / R[a_, a_]
        if not abs(cf[a_]) <= _PRED_CMAX:
            return False
    # u = h + sum_a cf_a (S_a / s_a - h), h = S_head / s_head, written as
    # h (1 - sum_a cf_a) + sum_a (cf_a / s_a) S_a, times the new data's scale
    ch = 1.0
    for a_ in range(nk):
        ch -= cf[a_]
        scl[a_] *= cf[a_] * snew
    ch *= ish * snew
    u = np.empty(n)
    for t in range(n):
        u[t] = ch * Sh[t]
    for a_ in range(nk):
        Sc = W[3 * slots[a_] + 2]
        ca = scl[a_]
        for t in range(n):
            u[t] += ca * Sc[t]
    for t in range(nc):
        px[ii[t], jj[t]] = u[t]
        py[ii[t], jj[t]] = u[nc + t]
    return True


@njit(cache=True)
def _data_scale(g, nc):
    """The sum of the bound over the contact elements (1 when there is none): the scale of a
    solve's data and solution (TANG is homogeneous of degree one in w / cs and g)."""
    s = 0.0
    for t in range(nc):
        s += g[t]
    return s if s > 0.0 else 1.0


@njit(cache=True, fastmath=True)
def _dot(u, v, n):
    """Dot product of the first ``n`` entries (no BLAS call: no thread start-up or spinning
    per call); fastmath only lets the compiler reorder the sum into SIMD lanes."""
    s = 0.0
    for k in range(n):
        s += u[k] * v[k]
    return s


@njit(cache=True)
def _solve_spd(M, r):
    """Solve the small symmetric least-squares normal equations, Tikhonov-regularised Cholesky."""
    n = r.shape[0]
    tr = 0.0
    for i in range(n):
        tr += M[i, i]
    eps = 1e-12 * tr / max(n, 1) + 1e-300
    for i in range(n):
        M[i, i] += eps
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = math.sqrt(s) if s > 0.0 else 1e-300
            else:
                L[i, j] = s / L[j, j]
    y = np.zeros(n)
    for i in range(n):
        s = r[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    z = np.zeros(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * z[k]
        z[i] = s / L[i, i]
    return z


# ---- the start of a solve and what it keeps ------------------------------------------------
@njit(cache=True)
def _history(DX, DF, Mt, state, m, n, nc, chk):
    """The Anderson pairs a solve on ``n`` unknowns may use: ``(DX, DF, Mt, nhist, slot)``, the
    kept arrays with their pair count and next slot when they are large enough and hold pairs
    of the same contact set (``nc`` elements, checksum ``chk``), fresh empty ones when too small."""
    mm = max(m, 1)
    nhist = 0
    slot = 0
    if DX.shape[0] < mm or DX.shape[1] < n or DF.shape[0] < mm or DF.shape[1] < n \
            or Mt.shape[0] < mm or Mt.shape[1] < mm or state.shape[0] < 4:
        DX = np.zeros((mm, n))
        DF = np.zeros((mm, n))
        Mt = np.zeros((mm, mm))
        if state.shape[0] >= 2:
            state[0] = 0
            state[1] = 0
    elif state[2] == nc and state[3] == chk:
        nhist = min(state[0], m)
        slot = state[1] % mm
    return DX, DF, Mt, nhist, slot


@njit(cache=True)
def _problem_data(ii, jj, px, py, wx, wy, g, cs, bounded):
    """``(p1, d)`` on the contact elements ``ii, jj``: the incoming start ``p1 = (px, py)`` and
    the solve's data ``d = (w / cs, g)``, the rigid slip in traction units and the bound."""
    nc = ii.shape[0]
    n = 2 * nc
    p1 = np.empty(n)
    dv = np.empty(3 * nc)
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        p1[t] = px[i, j]
        p1[nc + t] = py[i, j]
        dv[t] = wx[i, j] / cs
        dv[nc + t] = wy[i, j] / cs
        dv[n + t] = g[i, j] if bounded else 0.0
    return p1, dv


@njit(cache=True)
def _ring_start(W, state, p1, rchk, nc):
    """``(fromlast, nsol, head)``: whether the start ``p1`` is the newest solution of the
    predictor's ring (same contact set and bound, key ``rchk``), the ring's usable solves then,
    and its newest entry. Only such a start may the predictor or the stored slip replace."""
    n = 2 * nc
    fromlast = False
    nsol = 0
    head = 0
    if state[5] == rchk and state[2] == nc and state[4] >= 1:
        head = state[7] % PRED_SOLVES
        Sl = W[3 * head + 2]
        fromlast = True
        for t in range(n):
            if p1[t] != Sl[t]:
                fromlast = False
                break
        if fromlast:
            nsol = min(state[4], PRED_SOLVES)
    return fromlast, nsol, head


@njit(cache=True)
def _rescale_start(W, head, dv, px, py, ii, jj):
    """After a large jump of the rigid slip (``|w - w1| > |w|``: e.g. to near-zero creepage or
    a sign flip) the last solution ``p1`` is a worse start than zero; scale it by ``lambda``,
    the least-squares factor of ``w`` on ``w1`` (on the linear problem its error
    ``|w - lambda w1|`` is never larger than zero's ``|w|``). Returns whether it did."""
    nc = ii.shape[0]
    n = 2 * nc
    Dw1 = W[3 * head]
    s00 = 0.0
    s01 = 0.0
    s11 = 0.0
    for t in range(n):
        s00 += dv[t] * dv[t]
        s01 += dv[t] * Dw1[t]
        s11 += Dw1[t] * Dw1[t]
    if s11 > 0.0 and s00 - 2.0 * s01 + s11 > s00:
        lam = s01 / s11
        for t in range(nc):
            px[ii[t], jj[t]] *= lam
            py[ii[t], jj[t]] *= lam
        return True
    return False


@njit(cache=True)
def _stored_start(W, key, ii, jj, g, bounded, px, py, wx, wy, sx, sy):
    """Start from the last converged solve's iterate ``x`` (``W[_R_X]``) with its kept slip
    ``s = w + B x`` (``W[_R_BX]``, into ``sx, sy``): the first slip then needs no FFT product.
    Only for the same kernel (``key``) and when ``x`` lies within this call's bound (a changed
    pressure would clip it, and ``B x`` would no longer be the slip marched from). Returns
    whether it did."""
    nc = ii.shape[0]
    mx, my = px.shape
    for t in range(_NKEY):
        if W[_R_CACHE, _NHDR + t] != key[t]:
            return False
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        # (x was projected onto the bound it was computed with: |x| = g to rounding)
        if bounded and W[_R_X, t] * W[_R_X, t] + W[_R_X, nc + t] * W[_R_X, nc + t] \
                > g[i, j] * g[i, j] * (1.0 + 1e-12):
            return False
    for i in range(mx):
        for j in range(my):
            sx[i, j] = wx[i, j]
            sy[i, j] = wy[i, j]
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        px[i, j] = W[_R_X, t]
        py[i, j] = W[_R_X, nc + t]
        sx[i, j] += W[_R_BX, t]
        sy[i, j] += W[_R_BX, nc + t]
    return True


@njit(cache=True)
def _keep_iterate(W, state, key, ii, jj, px, py, sx, sy, wx, wy):
    """Keep a converged solve's last iterate ``x = (px, py)`` and its ``B x = s - w`` with the
    kernel key, for :func:`_stored_start` of the next call."""
    nc = ii.shape[0]
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        W[_R_X, t] = px[i, j]
        W[_R_X, nc + t] = py[i, j]
        W[_R_BX, t] = sx[i, j] - wx[i, j]
        W[_R_BX, nc + t] = sy[i, j] - wy[i, j]
    for t in range(_NKEY):
        W[_R_CACHE, _NHDR + t] = key[t]
    state[6] = 1


@njit(cache=True)
def _ring_store(W, state, converged, rchk, dv, px, py, ii, jj):
    """A converged solve joins the predictor's ring (its data ``dv`` and solution); any other
    empties it."""
    nc = ii.shape[0]
    n = 2 * nc
    if not converged:
        state[4] = 0
        return
    kept = min(state[4], PRED_SOLVES - 1) if state[5] == rchk and state[4] > 0 else 0
    h = (state[7] + 1) % PRED_SOLVES if kept > 0 else 0
    Dw = W[3 * h]
    Dg = W[3 * h + 1]
    Sl = W[3 * h + 2]
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        Dw[t] = dv[t]
        Dw[nc + t] = dv[nc + t]
        Dg[t] = dv[n + t]
        Sl[t] = px[i, j]
        Sl[nc + t] = py[i, j]
    state[4] = kept + 1
    state[5] = rchk
    state[7] = h
