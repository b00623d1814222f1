"""The steady-rolling tangential problem TANG of the exact solver: the element solver, the
upwind marching step and its Anderson-accelerated iteration (:func:`tang_steady_ws`)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._influence_kernels import _nice, _slip_box, _slip_into
from ._workspace import (_NHDR, _NKEY, _R_CACHE, _R_X, _box_spectra_cached, _contact_list, _dot,
                         _history, _keep_iterate, _kernel_key, _predict, _problem_data,
                         _rescale_start, _ring_start, _ring_store, _solve_spd, _stored_start)


@njit(cache=True, inline="always")
def _sigma_start(rx2, ry2, cx, cy):
    """Newton's start for the slip magnitude sigma of one element: the root of the isotropic
    problem with the r-weighted mean coefficient (exact when cx = cy), clipped at 0 (a NaN
    stays NaN: the caller's convergence test then fails loudly)."""
    r2 = rx2 + ry2
    sig = math.sqrt(r2) - (rx2 * cx + ry2 * cy) / r2
    return 0.0 if sig < 0.0 else sig


@njit(cache=True)
def local_solve(rx, ry, dxx, dyy, g, bounded):
    """Exact solution of one element's problem with all other tractions fixed.

    Slip ``s = r + D p`` with ``D = diag(dxx, dyy)`` (the element's own steady-rolling
    coefficients; the xy-term vanishes by symmetry). Adhesion: ``s = 0`` if then ``|p| <= g``;
    otherwise slip with ``|p| = g`` and ``p = -g s/|s|``: ``p_k = -g r_k / (sigma + g d_k)``
    with ``sigma = |s| >= 0`` the root of ``sum_k r_k^2 / (sigma + g d_k)^2 = 1`` (Newton on
    ``1/sqrt(sum) - 1``, which is linear in ``sigma`` when ``dxx = dyy``).
    This is the element solver of Vollebregt's ConvexGS (J. Optim. Theory Appl. 87, 1995).
    Returns ``(px, py, adhesion)``.
    """
    tx = -rx / dxx
    ty = -ry / dyy
    if (not bounded) or tx * tx + ty * ty <= g * g:
        return tx, ty, True
    if g <= 0.0:
        return 0.0, 0.0, False
    # start at the root of the isotropic problem with the r-weighted mean coefficient (exact
    # when dxx = dyy); Newton converges quadratically from there: a step below 1e-8 of the
    # scale leaves an error of order 1e-16, so that step is the last one
    rx2 = rx * rx
    ry2 = ry * ry
    cx = g * dxx
    cy = g * dyy
    sig = _sigma_start(rx2, ry2, cx, cy)
    scl = 1e-8 * (cx + cy)
    for _ in range(60):
        iax = 1.0 / (sig + cx)
        iay = 1.0 / (sig + cy)
        ux = rx2 * iax * iax
        uy = ry2 * iay * iay
        isq = 1.0 / math.sqrt(ux + uy)
        # psi = isq - 1, dpsi/dsigma = isq^3 (ux iax + uy iay)
        step = (isq - 1.0) / (isq * isq * isq * (ux * iax + uy * iay))
        sig = sig - step
        if sig < 0.0:
            sig = 0.0
        if abs(step) <= scl + 1e-8 * sig:
            break
    vx = rx / (sig + cx)
    vy = ry / (sig + cy)
    f = g / math.sqrt(vx * vx + vy * vy)
    return -f * vx, -f * vy, False


@njit(cache=True)
def tang_residual(sx, sy, px, py, g, inc, dxx, dyy, bounded):
    """Fixed-point residual max_I |P_I(p) - p_I| of the element solver, and its scale.

    Zero exactly at a solution of the discrete TANG problem (adhesion: s = 0, |p| <= g;
    slip: |p| = g, p opposite to s). The scale is the largest traction max(|p|, |P(p)|).
    """
    mx, my = px.shape
    res = 0.0
    scl = 0.0
    for i in range(mx):
        for j in range(my):
            if not inc[i, j]:
                continue
            rx = sx[i, j] - dxx * px[i, j]
            ry = sy[i, j] - dyy * py[i, j]
            qx, qy, adh = local_solve(rx, ry, dxx, dyy, g[i, j], bounded)
            d = math.hypot(qx - px[i, j], qy - py[i, j])
            if d > res:
                res = d
            a = max(math.hypot(px[i, j], py[i, j]), math.hypot(qx, qy))
            if a > scl:
                scl = a
    return res, scl


@njit(cache=True, error_model="numpy")
def march(sx, sy, px, py, qx, qy, g, inc, bounded, dxx, dyy, alpha, adhesion):
    """Preconditioning step: p_new from the upwind-local model of the slip, march along x.

    In each grid line the elements are solved from the leading edge (largest x) to the
    trailing edge with the local model ``s'_I = s_I + alpha D (dp_I - dp_(I+1))`` of the slip
    (``D`` = the element's own coefficient, ``dp`` = change of traction, ``I+1`` the upstream
    neighbour); ``B(k=-1, l=0) = -B(0, 0)`` exactly, so this is the discrete upwind derivative
    of the local response, the structure of Kalker's FASTSIM. Each element obeys Coulomb's law
    exactly (:func:`local_solve`). Fixed points are exactly the solutions of TANG. The result
    goes to ``qx, qy``, the element states to ``adhesion``; returns the number of adhesion
    elements.

    The elements of one row (fixed x) are independent of each other, so a row is solved in
    passes over contiguous memory that the compiler vectorises: the adhesion trial for all,
    then :func:`local_solve`'s Newton iteration with a fixed number of steps for the gathered
    slipping elements; an element whose last Newton step is not yet negligible (1e-8 of the
    scale: quadratic convergence leaves an error of order 1e-16) is solved again by
    :func:`local_solve` itself.
    """
    mx, my = px.shape
    ax = alpha * dxx
    ay = alpha * dyy
    iax = 1.0 / ax
    iay = 1.0 / ay
    nadh = 0
    dpx = np.zeros(my)
    dpy = np.zeros(my)
    rx = np.empty(my)
    ry = np.empty(my)
    slip = np.empty(my, dtype=np.bool_)
    ok = np.empty(my, dtype=np.bool_)
    js = np.empty(my, dtype=np.int64)
    ra = np.empty(my)
    rb = np.empty(my)
    rg = np.empty(my)
    for i in range(mx - 1, -1, -1):
        sxi = sx[i]
        syi = sy[i]
        pxi = px[i]
        pyi = py[i]
        qxi = qx[i]
        qyi = qy[i]
        gi = g[i]
        nslip = 0
        # pass 1: local slip residual with the upstream change, adhesion trial
        for j in range(my):
            a = sxi[j] - ax * (pxi[j] + dpx[j])
            b = syi[j] - ay * (pyi[j] + dpy[j])
            rx[j] = a
            ry[j] = b
            tx = -a * iax
            ty = -b * iay
            qxi[j] = tx
            qyi[j] = ty
            sl = not (tx * tx + ty * ty <= gi[j] * gi[j])     # NaN bound: slip (NaN out)
            slip[j] = sl
            nslip += sl
        if bounded and nslip > 0:
            # pass 2: the row's slipping contact elements, gathered, solved by Newton's method
            # with a fixed number of steps, branch-free so that it vectorises; the root sigma
            # of psi = S^(-1/2) - 1, S = sum_k r_k^2 / (sigma + g d_k)^2, as in local_solve,
            # with the step psi / psi' = S (1 - sqrt(S)) / w, w = sum_k r_k^2 / (sigma + g d_k)^3
            ns = 0
            for j in range(my):
                if slip[j] and inc[i, j]:
                    js[ns] = j
                    ra[ns] = rx[j]
                    rb[ns] = ry[j]
                    rg[ns] = gi[j]
                    ns += 1
            for t in range(ns):
                gj = rg[t]
                a = ra[t]
                b = rb[t]
                rx2 = a * a
                ry2 = b * b
                cx = gj * ax
                cy = gj * ay
                sig = _sigma_start(rx2, ry2, cx, cy)
                step = 0.0
                for _ in range(2):
                    P = sig + cx
                    Q = sig + cy
                    D = 1.0 / (P * Q)
                    jx = Q * D
                    jy = P * D
                    ux = rx2 * jx * jx
                    uy = ry2 * jy * jy
                    S = ux + uy
                    step = S * (1.0 - math.sqrt(S)) / (ux * jx + uy * jy)
                    sig = sig - step
                    sig = sig if sig > 0.0 else 0.0
                # p = -g v / |v|, v_k = r_k / (sigma + g d_k): the common factor cancels
                vx = a * (sig + cy)
                vy = b * (sig + cx)
                f = gj / math.sqrt(vx * vx + vy * vy)
                ok[t] = abs(step) <= 1e-8 * (cx + cy + sig)
                ra[t] = -f * vx
                rb[t] = -f * vy
            for t in range(ns):
                j = js[t]
                if ok[t]:
                    qxi[j] = ra[t]
                    qyi[j] = rb[t]
                else:
                    tx, ty, _ = local_solve(rx[j], ry[j], ax, ay, gi[j], True)
                    qxi[j] = tx
                    qyi[j] = ty
        # pass 3: outside the contact, stragglers of the Newton iteration, upstream change
        for j in range(my):
            if not inc[i, j]:
                qxi[j] = 0.0
                qyi[j] = 0.0
                adhesion[i, j] = False
                dpx[j] = 0.0
                dpy[j] = 0.0
                continue
            s = bounded and slip[j]
            adhesion[i, j] = not s
            if not s:
                nadh += 1
            dpx[j] = qxi[j] - pxi[j]
            dpy[j] = qyi[j] - pyi[j]
    return nadh


@njit(cache=True)
def _clip(a, b, gg):
    """The traction (a, b) scaled back onto the bound |p| <= gg (scalars in and out: no array
    reference counting per element)."""
    a2 = a * a + b * b
    if a2 > gg * gg:
        f = gg / math.sqrt(a2) if a2 > 0.0 else 0.0
        return a * f, b * f
    return a, b


@njit(cache=True)
def _project(px, py, g, inc, bounded):
    mx, my = px.shape
    for i in range(mx):
        for j in range(my):
            if not inc[i, j]:
                px[i, j] = 0.0
                py[i, j] = 0.0
            elif bounded:
                px[i, j], py[i, j] = _clip(px[i, j], py[i, j], g[i, j])


@njit(cache=True)
def _fft_box(ii, jj, mx, my, grid_spectra):
    """``(i0, j0, nbx, nby, Mx, My, usebox)``: the contact elements' bounding box and its FFT
    size (padded to a fast length >= 2 n - 1), and whether the products run on it (exact there:
    the tractions vanish outside the contact, the slip outside it is not used). Not when it
    saves less than 10 % of the grid's doubled size and the grid's spectra are passed; without
    them (``grid_spectra`` False) the grid itself as a box."""
    nc = ii.shape[0]
    i0 = mx
    i1 = -1
    j0 = my
    j1 = -1
    for t in range(nc):
        i0 = min(i0, ii[t])
        i1 = max(i1, ii[t])
        j0 = min(j0, jj[t])
        j1 = max(j1, jj[t])
    return _box_of_bounds(i0, i1, j0, j1, mx, my, grid_spectra)


@njit(cache=True)
def fft_box_of(pn, grid_spectra):
    """:func:`_fft_box` of the elements where ``pn > 0`` (the contact of a pressure), without
    forming their list."""
    mx, my = pn.shape
    i0 = mx
    i1 = -1
    j0 = my
    j1 = -1
    for i in range(mx):
        for j in range(my):
            if pn[i, j] > 0.0:
                i0 = min(i0, i)
                i1 = max(i1, i)
                j0 = min(j0, j)
                j1 = max(j1, j)
    return _box_of_bounds(i0, i1, j0, j1, mx, my, grid_spectra)


@njit(cache=True)
def _box_of_bounds(i0, i1, j0, j1, mx, my, grid_spectra):
    """:func:`_fft_box` of the bounding box rows i0..i1, columns j0..j1 (i1 < i0: no element)."""
    nbx = max(i1 - i0 + 1, 1)
    nby = max(j1 - j0 + 1, 1)
    i0 = min(i0, mx - 1)
    j0 = min(j0, my - 1)
    Mxb = _nice(2 * nbx - 1)
    Myb = _nice(2 * nby - 1)
    usebox = Mxb * Myb < 0.9 * (4 * mx * my)
    if not usebox and not grid_spectra:
        return 0, 0, mx, my, 2 * mx, 2 * my, True
    return i0, j0, nbx, nby, Mxb, Myb, usebox


@njit(cache=True)
def _step_size(qx, qy, px, py, ii, jj, q, f, ftol, bounded, gsum):
    """The marching step ``f = q - p`` on the contact elements (``q, f`` filled) and its size:
    ``(rel, frel)``, the max norm relative to the largest marched traction max |q|, and (if
    ``ftol > 0``) the force-weighted ``sum |f_I| / sum g_I`` (``gsum``; without bound
    ``sum |q_I|``), else inf."""
    nc = ii.shape[0]
    res = 0.0
    # the scale: the largest traction max |q|, not the bound max g (with tractions far below
    # the bound, a large mu or tiny creepages, that would stop early and silently)
    scl = 0.0
    l1 = 0.0
    for t in range(nc):
        i = ii[t]
        j = jj[t]
        a_ = qx[i, j]
        b_ = qy[i, j]
        fx_ = a_ - px[i, j]
        fy_ = b_ - py[i, j]
        q[t] = a_
        q[nc + t] = b_
        f[t] = fx_
        f[nc + t] = fy_
        d = fx_ * fx_ + fy_ * fy_
        if d > res or d != d:
            res = d          # a NaN stays: never reported as converged
        if ftol > 0.0:
            l1 += math.sqrt(d)
            if not bounded:
                gsum += math.sqrt(a_ * a_ + b_ * b_)
        d = a_ * a_ + b_ * b_
        if d > scl * scl:
            scl = math.sqrt(d)
    res = math.sqrt(res)
    rel = res / scl if scl > 0.0 else res
    frel = math.inf
    if ftol > 0.0:
        frel = l1 / gsum if gsum > 0.0 else l1
    return rel, frel


@njit(cache=True)
def _anderson(x, q, f, qold, fold, DX, DF, Mt, rhs, rhsold, m, nhist, slot, it):
    """Anderson acceleration (Walker & Ni, SIAM J. Numer. Anal. 49, 2011) of the iterate
    ``x = q``: store the pair ``(q - qold, f - fold)`` in slot ``slot`` (from the second
    iteration on), then ``x -= sum_a gamma_a dq_a`` with ``gamma`` the least-squares
    coefficients of ``f`` on the stored ``df_a`` (normal equations; the new Gram column from
    ``df_a . f`` of this and the previous iteration). Returns ``(nhist, slot)``."""
    n = q.shape[0]
    c = -1
    if it > 1:
        c = slot
        slot = (slot + 1) % m
        dqc = DX[c]
        dfc = DF[c]
        for t in range(n):
            dqc[t] = q[t] - qold[t]
            dfc[t] = f[t] - fold[t]
        if nhist < m:
            nhist += 1
    for a_ in range(nhist):
        rhs[a_] = _dot(DF[a_], f, n)
    if c >= 0:
        # Gram matrix column c: df_a . df_c = df_a . f - df_a . f_old
        for a_ in range(nhist):
            if a_ != c:
                v = rhs[a_] - rhsold[a_]
                Mt[a_, c] = v
                Mt[c, a_] = v
        Mt[c, c] = _dot(DF[c], DF[c], n)
    for a_ in range(nhist):
        rhsold[a_] = rhs[a_]
    for t in range(n):
        qold[t] = q[t]
        fold[t] = f[t]
    if nhist > 0:
        gam = _solve_spd(Mt[:nhist, :nhist].copy(), rhs[:nhist].copy())
        for a_ in range(nhist):
            ga = gam[a_]
            dqa = DX[a_]
            for t in range(n):
                x[t] -= ga * dqa[t]
    return nhist, slot


@njit(cache=True)
def _extrapolated(x, q, f, qold, fold, DX, DF, Mt, rhs, rhsold, m, nhist, slot, it, px, py, g,
                  ii, jj, bounded):
    """The tractions a solve accepted on the force-step test returns: the Anderson iterate of
    its last step (:func:`_anderson`, projected onto the bound), written over the marched ``q``
    in ``px, py`` where it lies within that step's force-weighted size of ``q``
    (``sum |x_I - q_I| <= sum |f_I|``: the forces move by at most the step's bound, ``ftol``
    mu fn), else ``q`` is kept. The step test stops with an error of the order of ``ftol`` in
    ``q``; the iterate the next step would start from is closer to the fixed point, and the
    next call's predictor combines the kept solves: their own error, not the change of the
    data, would otherwise set the size of its first step. The step's pair joins the Anderson
    history either way; the adhesion mask stays the march's (slipping elements of the returned
    tractions may lie below the bound by up to the step's size). Returns ``(nhist, slot)``."""
    nc = ii.shape[0]
    for t in range(2 * nc):
        x[t] = q[t]
    nhist, slot = _anderson(x, q, f, qold, fold, DX, DF, Mt, rhs, rhsold, m, nhist, slot, it)
    step = 0.0
    move = 0.0
    for t in range(nc):
        step += math.sqrt(f[t] * f[t] + f[nc + t] * f[nc + t])
        if bounded:
            x[t], x[nc + t] = _clip(x[t], x[nc + t], g[ii[t], jj[t]])
        dx = x[t] - q[t]
        dy = x[nc + t] - q[nc + t]
        move += math.sqrt(dx * dx + dy * dy)
    if move <= step:
        for t in range(nc):
            px[ii[t], jj[t]] = x[t]
            py[ii[t], jj[t]] = x[nc + t]
    return nhist, slot


@njit(cache=True)
def tang_steady_ws(wx, wy, g, inc, bounded, px, py, Bnear, Bxx_hat, Bxy_hat, Byy_hat, cs,
                   alpha, memory, tol, maxit, DX, DF, Mt, state, W, ftol=0.0):
    """Steady-rolling tangential problem TANG: Anderson-accelerated upwind marching.

    Solves, on the contact elements ``inc``, ``s = w + B p`` with Coulomb's law ``|p| <= g``;
    ``s = 0`` where ``|p| < g`` (adhesion), ``p = -g s/|s|`` where ``s != 0`` (slip).
    ``px, py`` hold the start value (warm start) and are overwritten with the solution.
    ``bounded = False`` drops the friction bound (pure adhesion, the linear theory). ``Bnear``
    and the grid's slip spectra come from :func:`kernel_tables` (scale ``cs`` = 1/G).

    Iteration: (1) exact slip ``s = w + B p`` by FFT on the contact's bounding box
    (:func:`_fft_box`); (2) the marching step :func:`march` (Vollebregt's SteadyGS sweep order,
    CMCC 2010, with a FASTSIM-like local model, stiffened by ``alpha``; its fixed points are
    exactly the solutions of TANG); (3) stop when the step is <= ``tol`` or, if ``ftol > 0``,
    its force-weighted size <= ``ftol`` (:func:`_step_size`), accepting the marched tractions
    (on the force-step test the step's Anderson iterate, :func:`_extrapolated`);
    (4) otherwise Anderson acceleration over the last ``memory`` steps (:func:`_anderson`),
    projected back onto the bound. The history is cleared when the contact set differs or the
    residual grows tenfold.

    Workspace ``DX, DF, Mt, state, W`` (:func:`wheelrail.exact._workspace.new_workspace`),
    kept between calls: the Anderson pairs (kept for a warm start on the same contact set),
    the multi-secant predictor's ring of the last solves (:func:`_predict`; its start is
    exact to first order where the adhesion/slip split is fixed), the last iterate with its
    slip (:func:`_stored_start`), the cached box spectra. Smaller workspaces work with less:
    with at most ``_R_CACHE`` rows without the cache and the stored slip, with at most
    ``_R_X`` rows or fewer than 8 counters without the predictor too.

    Returns ``(iterations, residual, converged, adhesion)``.
    """
    mx, my = px.shape
    dxx = Bnear[0, mx - 1, my - 1] * cs
    dyy = Bnear[2, mx - 1, my - 1] * cs
    ii, jj, chk = _contact_list(inc)
    nc = ii.shape[0]
    n = 2 * nc
    qx = np.zeros((mx, my))
    qy = np.zeros((mx, my))
    sx = wx.copy()
    sy = wy.copy()
    i0, j0, nbx, nby, Mxb, Myb, usebox = _fft_box(ii, jj, mx, my, Bxx_hat.shape[0] == 2 * mx)
    if usebox:
        Kb = _box_spectra_cached(Bnear, mx, my, i0, j0, nbx, nby, Mxb, Myb, W)
    else:
        Kb = np.empty((3, 1, 1), dtype=np.complex128)
    S = np.empty((2, Bxx_hat.shape[0], Bxx_hat.shape[1]), dtype=np.complex128)
    adhesion = np.zeros((mx, my), dtype=np.bool_)
    m = max(memory, 0)
    mm = max(m, 1)
    DX, DF, Mt, nhist, slot = _history(DX, DF, Mt, state, m, n, nc, chk)
    p1, dv = _problem_data(ii, jj, px, py, wx, wy, g, cs, bounded)
    ring = W.shape[0] > _R_X and W.shape[1] >= n and state.shape[0] >= 8
    # the ring's and the stored slip's key: contact set and whether the bound applies
    rchk = 2 * chk + (1 if bounded else 0)
    fromlast = False
    nsol = 0
    head = 0
    if ring:
        fromlast, nsol, head = _ring_start(W, state, p1, rchk, nc)
    predicted = False
    if nsol >= 2:
        predicted = _predict(W, dv, nc, nsol, head, ii, jj, px, py)
    if fromlast and not predicted and _rescale_start(W, head, dv, px, py, ii, jj):
        fromlast = False     # the kept iterate and its slip no longer belong to the start
    x = np.zeros(n)
    q = np.zeros(n)
    f = np.zeros(n)
    qold = np.zeros(n)
    fold = np.zeros(n)
    rhs = np.zeros(mm)
    rhsold = np.zeros(mm)
    stored = False
    haskey = W.shape[0] > _R_CACHE and W.shape[1] >= _NHDR + _NKEY
    key = _kernel_key(Bnear, cs, mx, my)
    if not predicted and haskey and fromlast and state[6] == 1:
        stored = _stored_start(W, key, ii, jj, g, bounded, px, py, wx, wy, sx, sy)
    if state.shape[0] >= 8:
        state[6] = 0
    # no rigid slip on the contact: the solution is p = 0 (a warm start would approach it only
    # geometrically, and the step test is relative to the tractions): start there
    wzero = True
    for t in range(n):
        if dv[t] != 0.0:
            wzero = False
            break
    if wzero:
        stored = False
        px[:, :] = 0.0
        py[:, :] = 0.0
    _project(px, py, g, inc, bounded)
    gsum = 0.0
    if bounded:
        for t in range(nc):
            gsum += g[ii[t], jj[t]]
    it = 0
    rel = 0.0
    converged = False
    best = 1e300
    while True:
        if stored:
            stored = False
        elif usebox:
            _slip_box(px, py, wx, wy, Kb, i0, j0, nbx, nby, Myb, cs, sx, sy)
        else:
            _slip_into(px, py, wx, wy, Bxx_hat, Bxy_hat, Byy_hat, cs, sx, sy, S)
        march(sx, sy, px, py, qx, qy, g, inc, bounded, dxx, dyy, alpha, adhesion)
        rel, frel = _step_size(qx, qy, px, py, ii, jj, q, f, ftol, bounded, gsum)
        if rel < best:
            best = rel
        elif rel > 10.0 * best:
            nhist = 0            # stale secant pairs: restart the acceleration
            slot = 0
            best = rel
        if rel <= tol or frel <= ftol:
            converged = True
            if haskey and W.shape[1] >= n and state.shape[0] >= 8:
                # the next warm start's stored slip (the returned tractions join the ring below)
                _keep_iterate(W, state, key, ii, jj, px, py, sx, sy, wx, wy)
            px[:, :] = qx
            py[:, :] = qy
            if rel > tol and m > 0:
                nhist, slot = _extrapolated(x, q, f, qold, fold, DX, DF, Mt, rhs, rhsold, m,
                                            nhist, slot, it + 1, px, py, g, ii, jj, bounded)
            break
        if it >= maxit or rel != rel:
            break
        it += 1
        for t in range(n):
            x[t] = q[t]
        if m > 0:
            nhist, slot = _anderson(x, q, f, qold, fold, DX, DF, Mt, rhs, rhsold, m, nhist,
                                    slot, it)
        for t in range(nc):
            i = ii[t]
            j = jj[t]
            if bounded:
                px[i, j], py[i, j] = _clip(x[t], x[nc + t], g[i, j])
            else:
                px[i, j] = x[t]
                py[i, j] = x[nc + t]
    state[0] = nhist
    state[1] = slot
    if state.shape[0] >= 4:
        state[2] = nc
        state[3] = chk
    if ring:
        _ring_store(W, state, converged, rchk, dv, px, py, ii, jj)
    if state.shape[0] >= 9:
        state[8] = it
    return it, rel, converged, adhesion
