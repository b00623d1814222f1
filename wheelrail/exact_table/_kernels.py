"""Nopython evaluation of the tabulated exact theory (:mod:`wheelrail.exact_table`).

:func:`exact_table_totals` takes the table as two plain arrays (``coef``, ``meta``, from
:meth:`wheelrail.exact_table.ExactTable.arrays`) so that a caller's own numba kernel can hold
them; no global state, no allocation.

Coordinates (module doc of :mod:`wheelrail.exact_table`): ``l = ln(a/b)``, the compressed
creepage magnitude ``t = r / (1 + r)`` and the direction angles ``theta`` (in the plane of
xi', eta') and ``beta`` (elevation towards phi') of the scaled creepages, folded onto the table's
quarter sphere ``xi' >= 0, eta' >= 0`` by the two symmetries of steady rolling on a Hertzian
ellipse. The table holds the coefficients of a tensor-product cubic B-spline (C2 inside; C1 and
C2 across the folds, since the spline is fitted on the whole sphere) on uniform knots in ``l``,
``t`` and ``theta`` and on the table's beta nodes (uniform but for split steps next to the poles,
their knots in ``meta``); the spline gives ``Q = F / t`` of the normalised totals
``F = (Fx / (mu fn), Fy / (mu fn), Mz / (mu fn sqrt(ab)))``; ``ccoef`` the spline in ``l`` of
the creepage coefficients (C11, C22, C_phi) that define the scaled creepages.
"""
from __future__ import annotations

import math

import numba as nb

#: indices into ``meta``
M_NU, M_L0, M_DL, M_NAB, M_NT, M_NTH, M_NBE = range(7)
#: length of ``meta``'s head; the ``nbe + 4`` beta knots follow it (knots ``-2 .. nbe + 1``:
#: the nodes and two of their images under the double cover beyond each pole)
NMETA = 7


@nb.njit(cache=True, inline="always")
def _locate(x, n):
    """Interval ``i`` (0 <= i <= n - 2) of the uniform node coordinate ``x`` in [0, n - 1] and
    the four cubic B-spline weights at the local coordinate ``u = x - i``."""
    i = int(math.floor(x))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    u = x - i
    v = 1.0 - u
    u2 = u * u
    u3 = u2 * u
    return i, v * v * v / 6.0, (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0, \
        (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0, u3 / 6.0


@nb.njit(cache=True, inline="always")
def bspline_weights(x, k0, k1, k2, k3, k4, k5):
    """The four cubic B-spline weights at ``x`` in the knot interval [k2, k3) of the knots
    ``k0 < .. < k5`` (Cox-de Boor recursion, de Boor 1978, ch. IX), of the B-splines centred on
    the knots k1 .. k4; on uniform knots those of :func:`_locate`."""
    l1 = x - k2
    l2 = x - k1
    l3 = x - k0
    r1 = k3 - x
    r2 = k4 - x
    r3 = k5 - x
    t = 1.0 / (r1 + l1)
    n0 = r1 * t
    n1 = l1 * t
    t = n0 / (r1 + l2)
    m0 = r1 * t
    s = l2 * t
    t = n1 / (r2 + l1)
    m1 = s + r2 * t
    m2 = l1 * t
    t = m0 / (r1 + l3)
    w0 = r1 * t
    s = l3 * t
    t = m1 / (r2 + l2)
    w1 = s + r2 * t
    s = l2 * t
    t = m2 / (r3 + l1)
    w2 = s + r3 * t
    w3 = l1 * t
    return w0, w1, w2, w3


@nb.njit(cache=True, inline="always")
def _locate_knots(x, meta, n):
    """Interval ``i`` (0 <= i <= n - 2) of ``x`` among the ``n`` beta nodes of ``meta`` and its
    four B-spline weights (:func:`bspline_weights`)."""
    k = NMETA + 2                                  # meta[k + j] is knot j
    lo = meta[k]
    hi = meta[k + n - 1]
    i = int((x - lo) / (hi - lo) * (n - 1))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    while i > 0 and x < meta[k + i]:
        i -= 1
    while i < n - 2 and x >= meta[k + i + 1]:
        i += 1
    w0, w1, w2, w3 = bspline_weights(x, meta[k + i - 2], meta[k + i - 1], meta[k + i],
                                     meta[k + i + 1], meta[k + i + 2], meta[k + i + 3])
    return i, w0, w1, w2, w3


@nb.njit(cache=True)
def exact_table_totals(coef, ccoef, meta, a, b, fn, xi, eta, phi, mu, G, nu):
    """(fx, fy, mz) of the tabulated exact theory, rail on wheel, SI units.

    ``coef`` (float64, shape (nab + 2, nt + 2, nth + 2, nbe + 2, 3)), ``ccoef`` (float64,
    shape (nab + 2, 3)) and ``meta`` (float64, :data:`NMETA` + nbe + 4) from
    :meth:`wheelrail.exact_table.ExactTable.arrays`; the other arguments as
    in the other ``*_totals`` kernels (``G`` combined shear modulus, ``nu`` Poisson's ratio).
    Returns NaN forces where the table does not apply: ``a/b`` outside its range, ``nu`` not
    the table's (|difference| > 1e-9), non-finite or negative ``mu``, ``a``, ``b``, ``fn``.
    """
    nan = math.nan
    if not (a > 0.0 and b > 0.0 and fn >= 0.0 and mu >= 0.0 and G > 0.0
            and math.isfinite(mu) and math.isfinite(fn)):
        return nan, nan, nan
    if abs(nu - meta[M_NU]) > 1e-9:
        return nan, nan, nan
    if fn == 0.0 or mu == 0.0:
        return 0.0, 0.0, 0.0
    nab = int(meta[M_NAB])
    nt = int(meta[M_NT])
    nth = int(meta[M_NTH])
    nbe = int(meta[M_NBE])
    xl = (math.log(a / b) - meta[M_L0]) / meta[M_DL]
    if not (-1e-9 <= xl <= nab - 1 + 1e-9):
        return nan, nan, nan
    ia, wa0, wa1, wa2, wa3 = _locate(xl, nab)
    # creepage coefficients at a/b (spline in ln(a/b) only)
    c11 = 0.0
    c22 = 0.0
    cph = 0.0
    for q in range(4):
        w = wa0 if q == 0 else (wa1 if q == 1 else (wa2 if q == 2 else wa3))
        c11 += w * ccoef[ia + q, 0]
        c22 += w * ccoef[ia + q, 1]
        cph += w * ccoef[ia + q, 2]
    ab = a * b
    sab = math.sqrt(ab)
    muf = mu * fn
    k = G * ab / (3.0 * muf)
    sx = c11 * k * xi
    sy = c22 * k * eta
    sp = cph * k * sab * phi
    if not (math.isfinite(sx) and math.isfinite(sy) and math.isfinite(sp)):
        return nan, nan, nan
    # fold onto xi' >= 0, eta' >= 0: (-xi', eta', phi') -> (-Fx, Fy, Mz);
    # (xi', -eta', -phi') -> (Fx, -Fy, -Mz)
    gx = 1.0
    gy = 1.0
    if sx < 0.0:
        sx = -sx
        gx = -1.0
    if sy < 0.0:
        sy = -sy
        sp = -sp
        gy = -1.0
    h = math.hypot(sx, sy)
    r = math.hypot(h, sp)
    if r == 0.0:
        return 0.0, 0.0, 0.0
    # r / (1 + r) without overflow for huge creepages
    t = 1.0 / (1.0 + 1.0 / r)
    theta = math.atan2(sy, sx)
    beta = math.atan2(sp, h)
    it, wt0, wt1, wt2, wt3 = _locate(t * (nt - 1), nt)
    ith, wh0, wh1, wh2, wh3 = _locate(theta * (2.0 * (nth - 1) / math.pi), nth)
    ibe, wb0, wb1, wb2, wb3 = _locate_knots(beta, meta, nbe)
    qx = 0.0
    qy = 0.0
    qm = 0.0
    for p in range(4):
        wp = wa0 if p == 0 else (wa1 if p == 1 else (wa2 if p == 2 else wa3))
        for q in range(4):
            wq = wp * (wt0 if q == 0 else (wt1 if q == 1 else (wt2 if q == 2 else wt3)))
            for s in range(4):
                ws = wq * (wh0 if s == 0 else (wh1 if s == 1 else (wh2 if s == 2 else wh3)))
                for u in range(4):
                    w = ws * (wb0 if u == 0 else (wb1 if u == 1 else (wb2 if u == 2 else wb3)))
                    c = coef[ia + p, it + q, ith + s, ibe + u]
                    qx += w * c[0]
                    qy += w * c[1]
                    qm += w * c[2]
    return gx * t * qx * muf, gy * t * qy * muf, gy * t * qm * muf * sab
