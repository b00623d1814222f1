"""Tensor-product cubic B-spline of the table (the coefficients the nopython kernel
:func:`wheelrail.exact_table._kernels.exact_table_totals` evaluates).

Node layout (:mod:`wheelrail.exact_table`): values ``Q[iab, it, ith, ibe, 3]`` on the quarter
sphere of directions (``theta = ith * pi / (2 (nth - 1))`` in [0, pi/2], ``beta`` the table's
nodes in [-pi/2, pi/2], :func:`wheelrail.exact_table.build.beta_nodes`: uniform but for the
steps next to the poles, which may be split). On a coordinate with ``n`` nodes the spline has
the ``n + 2`` coefficients ``c[-1] .. c[n]`` of the cubic B-splines centred on the nodes
(``B_j`` spans the knots ``j - 2 .. j + 2``; on uniform knots the cardinal B-spline) and one
step beyond each end.

- ``l = ln(a/b)`` and ``t``: interpolation with the not-a-knot end conditions (third
  derivative continuous at the second and the last but one node);
- ``theta, beta``: the direction sphere is unfolded onto the torus ``theta`` in [0, 2 pi),
  ``beta`` in [-pi/2, 3 pi/2) (a double cover: ``(theta + pi, pi - beta)`` is the same direction)
  with the symmetries of :func:`fold`, and the spline is the periodic interpolating spline on
  that torus (knots: the nodes, continued by the double cover). It is therefore invariant under
  the symmetries (C2 across the folds and along every meridian through the poles), and the
  kernel needs only the coefficients over the quarter sphere and one step beyond.
"""
from __future__ import annotations

import math

import numpy as np

from ._kernels import bspline_weights


def not_a_knot_matrix(n: int) -> np.ndarray:
    """(n + 2, n) matrix taking values at ``n >= 4`` uniform nodes to the coefficients of their
    not-a-knot cubic spline interpolant."""
    if n < 4:
        raise ValueError(f"a not-a-knot cubic spline needs >= 4 nodes, got {n}")
    A = np.zeros((n + 2, n + 2))
    for i in range(n):                       # interpolation: (c[i-1] + 4 c[i] + c[i+1]) / 6
        A[i, i:i + 3] = (1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0)
    # third-derivative jump at node 1 and at node n - 2 vanishes
    A[n, 0:5] = (-1.0, 4.0, -6.0, 4.0, -1.0)
    A[n + 1, n - 3:n + 2] = (-1.0, 4.0, -6.0, 4.0, -1.0)
    rhs = np.zeros((n + 2, n))
    rhs[:n, :] = np.eye(n)
    return np.linalg.solve(A, rhs)


def periodic_matrix(n: int) -> np.ndarray:
    """(n, n) matrix taking values at ``n`` uniform nodes on a circle to the coefficients of
    their periodic cubic spline interpolant."""
    A = np.zeros((n, n))
    for i in range(n):
        A[i, (i - 1) % n] += 1.0 / 6.0
        A[i, i] += 4.0 / 6.0
        A[i, (i + 1) % n] += 1.0 / 6.0
    return np.linalg.inv(A)


def torus_knots(beta) -> np.ndarray:
    """The beta knots of the torus, [-pi/2, 3 pi/2): the nodes ``beta`` (ascending in
    [-pi/2, pi/2]) and their images ``pi - beta`` under the double cover."""
    beta = np.asarray(beta, dtype=float)
    return np.concatenate([beta, math.pi - beta[-2:0:-1]])


def periodic_knots_matrix(K, period: float) -> np.ndarray:
    """(n, n) matrix taking values at the ``n`` knots ``K`` (ascending, one period) to the
    coefficients of their periodic cubic spline interpolant (the B-spline ``B_j`` centred on
    knot ``j``); :func:`periodic_matrix` on uniform knots."""
    K = np.asarray(K, dtype=float)
    n = K.size
    A = np.zeros((n, n))
    for i in range(n):
        kk = [K[(i + m) % n] + period * ((i + m) // n) for m in range(-2, 4)]
        w = bspline_weights(K[i], *kk)
        for m in range(3):
            A[i, (i - 1 + m) % n] += w[m]
    return np.linalg.inv(A)


def direction(theta, beta):
    """Unit vector (xi', eta', phi') of the angles: (cos b cos t, cos b sin t, sin b)."""
    theta, beta = np.broadcast_arrays(np.asarray(theta, dtype=float),
                                      np.asarray(beta, dtype=float))
    cb = np.cos(beta)
    return np.stack([cb * np.cos(theta), cb * np.sin(theta), np.sin(beta)], axis=-1)


def fold(d):
    """Fold directions ``d`` (..., 3) onto ``xi' >= 0, eta' >= 0``; returns the folded
    directions and the sign factors of (Fx, Fy, Mz): ``(-xi', eta', phi')`` has forces
    ``(-Fx, Fy, Mz)``, ``(xi', -eta', -phi')`` has ``(Fx, -Fy, -Mz)`` (reflection y -> -y of
    the Hertzian problem; with the full reversal, which negates all forces)."""
    d = np.array(d, dtype=float, copy=True)
    g = np.ones(d.shape)
    nx = d[..., 0] < 0
    d[nx, 0] *= -1.0
    g[nx, 0] *= -1.0
    ny = d[..., 1] < 0
    d[ny, 1:] *= -1.0
    g[ny, 1:] *= -1.0
    return d, g


def torus_values(Q: np.ndarray, beta) -> np.ndarray:
    """Values on the torus grid (..., 4 (nth - 1), 2 (nbe - 1), 3) from the quarter-sphere
    values ``Q`` (..., nth, nbe, 3) at the beta nodes ``beta`` by :func:`fold`, made exactly
    invariant under the folds."""
    nth, nbe = Q.shape[-3], Q.shape[-2]
    beta = np.asarray(beta, dtype=float)
    if beta.shape != (nbe,) or not np.allclose(beta, -beta[::-1], atol=1e-12) or \
            abs(beta[0] + 0.5 * math.pi) > 1e-12 or np.any(np.diff(beta) <= 0):
        raise ValueError(f"beta nodes must ascend from -pi/2 to pi/2, symmetric about 0, one "
                         f"per Q column ({nbe}), got {beta!r}")
    if (nbe - 1) % 2:
        raise ValueError(f"nbe - 1 must be even (beta = 0 a node), got nbe = {nbe}")
    dth = 0.5 * math.pi / (nth - 1)
    Nt = 4 * (nth - 1)
    th = dth * np.arange(Nt)
    be = torus_knots(beta)
    Nb = be.size
    d = direction(th[:, None], be[None, :])
    d[np.abs(d) < 1e-12] = 0.0                 # exact zeros (poles, axes): folds by sign
    d, g = fold(d)
    tc = np.arctan2(d[..., 1], d[..., 0])
    bc = np.arctan2(d[..., 2], np.hypot(d[..., 0], d[..., 1]))
    jt = np.rint(tc / dth).astype(int)
    jb = np.abs(bc[..., None] - beta).argmin(-1)
    pole = (jb == 0) | (jb == nbe - 1)
    jt[pole] = 0
    if not (np.allclose(jt * dth, np.where(pole, 0.0, tc), atol=1e-9)
            and np.allclose(beta[jb], bc, atol=1e-9)):
        raise AssertionError("torus nodes do not fold onto table nodes")
    T = Q[..., jt, jb, :] * g
    # the solves hold the symmetries to their tolerance only (e.g. Fx ~ 1e-6 mu fn at xi' = 0):
    # average over the two folds, so that the spline is exactly invariant (a value that does
    # not vanish on a fold would become a jump there)
    i = np.arange(Nt)
    k = np.arange(Nb)
    ab_ = (2 * (nth - 1) - i) % Nt                  # theta -> pi - theta: (-Fx, Fy, Mz)
    T = 0.5 * (T + T[..., ab_, :, :] * np.array([-1.0, 1.0, 1.0]))
    a_t, a_b = (-i) % Nt, (nbe - 1 - k) % Nb         # (theta, beta) -> (-theta, -beta)
    T = 0.5 * (T + T[..., a_t, :, :][..., a_b, :] * np.array([1.0, -1.0, -1.0]))
    return T


def fit(Q: np.ndarray, beta) -> np.ndarray:
    """Coefficients (nab + 2, nt + 2, nth + 2, nbe + 2, 3) of the table's spline from the node
    values ``Q`` (nab, nt, nth, nbe, 3) at the beta nodes ``beta`` (module doc)."""
    Q = np.asarray(Q, dtype=float)
    nab, nt, nth, nbe, _ = Q.shape
    T = torus_values(Q, beta)                            # (nab, nt, Nt, Nb, 3)
    Nt, Nb = T.shape[2], T.shape[3]
    c = np.einsum("ij,abjdk->abidk", periodic_matrix(Nt), T)
    c = np.einsum("ij,abcjk->abcik", periodic_knots_matrix(torus_knots(beta), 2.0 * math.pi), c)
    c = np.einsum("ij,ajcdk->aicdk", not_a_knot_matrix(nt), c)
    c = np.einsum("ij,jbcdk->ibcdk", not_a_knot_matrix(nab), c)
    ith = np.arange(-1, nth + 1) % Nt
    ibe = np.arange(-1, nbe + 1) % Nb
    return np.ascontiguousarray(c[:, :, ith][:, :, :, ibe])


def fit_1d(y: np.ndarray) -> np.ndarray:
    """Not-a-knot coefficients (n + 2, ...) of values ``y`` (n, ...) on uniform nodes."""
    return np.tensordot(not_a_knot_matrix(y.shape[0]), y, axes=(1, 0))
