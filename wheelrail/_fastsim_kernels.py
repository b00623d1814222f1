"""Numba kernels of FASTSIM, Kalker's algorithm for the simplified theory (Kalker 1982).

Simplified theory (eq. 6-9 of the reference study): the surface displacement difference is
``u = L p``; in steady rolling the traction of a particle grows from zero at the leading edge
``x = +a(y)`` as it moves through the patch, ``dp/dx = w / L`` with the rigid slip
``w = (xi - phi y, eta + phi x)`` (docs/conventions.md), until it reaches the traction bound
``mu g``; there it slips and ``p`` is scaled back onto the bound.

Discretisation (ours): ``my`` strips of width ``dy = 2b/my`` at centres ``y_j``, each of half
length ``s_j = a sqrt(1 - y_j^2/b^2)`` cut into ``mx`` elements ``dx = 2 s_j/mx``. Tractions
live at element centres; the march from one centre to the next integrates the (linear in x)
slip exactly, the bound is checked at the centre, and the forces are midpoint sums. So the
adhesion solution is exact in x and the grid error of the linear limit is that of the
midpoint rule across the strips, O(my^-2) (tests/wheelrail/test_fastsim.py measures it). The
totals kernel sums the adhesion zone at a strip's leading edge in closed form instead of
element by element (parabolic bound) and, with Kalker's projection and 12 strips or more,
marches the strips side by side, one strip a vector lane (:func:`_march_lanes`); both give
the tractions of the element-by-element march to round-off. In
a slip zone ``march=0`` projects radially onto the bound (Kalker), first order in the element
size there; ``march=1`` follows the limit of that projection to second order (:func:`_advance`). The
bound's pressure is scaled so that its discrete integral equals ``fn`` exactly; hence
``|F| <= mu fn`` holds on every grid, and full slip gives ``mu fn``.

Bounds: ``bound=0`` Kalker's parabolic bound, eq. 9, ``g = 2 fn/(pi a b) (1 - x^2/a^2 -
y^2/b^2)``; ``bound=1`` the Hertzian (elliptic) bound ``g = 3 fn/(2 pi a b) sqrt(...)``.
Flexibilities: ``flex=0`` three flexibilities L1, L2, L3 (eq. 8), applied per creepage term;
``flex=1`` one weighted L = (|xi| L1 + |eta| L2 + sqrt(ab)|phi| L3)/sqrt(xi^2 + eta^2 + ab
phi^2) (Kalker 1982; Kalker 1990 §5.4); ``flex=2`` the three flexibilities blended towards one
combined flexibility as the creepage grows (Vollebregt & Voltr 2023, :func:`blended_flexibilities`).
"""
import math

import numpy as np
from numba import njit

from ._kalker_kernels import cij3


@njit(cache=True)
def flexibilities(a, b, G, nu):
    """L1, L2, L3 of eq. 8: L1 = 8a/(3 G C11), L2 = 8a/(3 G C22), L3 = pi a^2/(4 G sqrt(ab) C23)."""
    c11, c22, c23 = cij3(a / b, nu)
    L1 = 8.0 * a / (3.0 * G * c11)
    L2 = 8.0 * a / (3.0 * G * c22)
    L3 = math.pi * a * a / (4.0 * G * math.sqrt(a * b) * c23)
    return L1, L2, L3


@njit(cache=True)
def blended_flexibilities(a, b, fn, xi, eta, phi, mu, G, nu):
    """L1, L2, L3 of eq. 8 blended towards one combined flexibility L_c as the creepage grows:
    E.A.H. Vollebregt, P. Voltr, "Improved accuracy for FASTSIM using one or three flexibility
    values", Vehicle System Dynamics 61(1) (2023) 309-317, as CONTACT applies it to Hertzian
    cases (its user guide, "Flexibilities of the simplified theory"; src/m_hertz.f90):

    - L_c = (xi^2 + eta^2 + psi^2) / (xi^2/L1 + eta^2/L2 + psi^2/L3), psi = phi * (3 pi a / 32)
      (spin scaled by the ratio (pi a^2/4) / (8a/3) of the numerators of L3 and L1),
    - weight w = min(1, f/3), f = sqrt((xi^2 + eta^2) / (xi_c^2 + eta_c^2)), with the creepages
      of full sliding in the linear theory xi_c = mu fn / (G ab C11), eta_c = mu fn / (G ab C22),
    - L_i <- (1 - w) L_i + w L_c.

    Small creepage keeps Kalker's three values (the linear theory); at three times the
    saturation creepage one flexibility remains, so that full sliding opposes the rigid slip."""
    L1, L2, L3 = flexibilities(a, b, G, nu)
    c11, c22, _c23 = cij3(a / b, nu)
    psi = phi * (3.0 * math.pi * a / 32.0)
    num = xi * xi + eta * eta + psi * psi
    den = xi * xi / L1 + eta * eta / L2 + psi * psi / L3
    if num == 0.0 or not den > 0.0:
        return L1, L2, L3
    Lc = num / den
    ab = a * b
    xc = mu * fn / (G * ab * c11)
    ec = mu * fn / (G * ab * c22)
    w = min(1.0, math.sqrt((xi * xi + eta * eta) / (xc * xc + ec * ec)) / 3.0)
    return (1.0 - w) * L1 + w * Lc, (1.0 - w) * L2 + w * Lc, (1.0 - w) * L3 + w * Lc


@njit(cache=True)
def _slip_gains(a, b, fn, xi, eta, phi, mu, G, nu, flex):
    """Coefficients (gx, gsx, gy, gsy) with dp_x/dx = gx + gsx*y, dp_y/dx = gy + gsy*x."""
    if flex == 2:
        L1, L2, L3 = blended_flexibilities(a, b, fn, xi, eta, phi, mu, G, nu)
    else:
        L1, L2, L3 = flexibilities(a, b, G, nu)
    if flex == 1:
        c = math.sqrt(a * b)
        nrm = math.sqrt(xi * xi + eta * eta + c * c * phi * phi)
        if nrm > 0.0:
            L = (abs(xi) * L1 + abs(eta) * L2 + c * abs(phi) * L3) / nrm
        else:
            L = 0.5 * (L1 + L2)
        L1 = L
        L2 = L
        L3 = L
    return xi / L1, -phi / L3, eta / L2, phi / L3


@njit(cache=True)
def _bound_at(x, y, a, b, bound):
    q = 1.0 - (x / a) ** 2 - (y / b) ** 2
    if q <= 0.0:
        return 0.0
    return q if bound == 0 else math.sqrt(q)


def _strip_sums(n):
    """``S[my] = sum_j (1 - y_j^2/b^2)^(3/2)`` over the centres of ``my`` equal strips, for
    my < n: the parabolic bound's integral is ``(4/3) a dy S (1 + 1/(2 mx^2))``."""
    out = np.zeros(n)
    for my in range(1, n):
        y = -1.0 + (np.arange(my) + 0.5) * (2.0 / my)
        out[my] = np.sum((1.0 - y * y) ** 1.5)
    return out


_NSTRIP_SUMS = 1025
STRIP_SUMS = _strip_sums(_NSTRIP_SUMS)


def _strip_roots(n):
    """``R[my, j] = sqrt(1 - y_j^2/b^2)`` at strip j's centre of ``my`` equal strips (my < n):
    each strip's half-length over a, so the totals kernel takes no square root per strip."""
    out = np.zeros((n, n))
    for my in range(1, n):
        y = -1.0 + (np.arange(my) + 0.5) * (2.0 / my)
        out[my, :my] = np.sqrt(1.0 - y * y)
    return out


_NSTRIP_ROOTS = 65
STRIP_ROOTS = _strip_roots(_NSTRIP_ROOTS)


@njit(cache=True)
def _bound_scale(a, b, fn, mu, mx, my, bound):
    """mu * peak bound pressure, scaled so that the discrete (midpoint) integral of the bound
    over all elements is mu * fn."""
    dy = 2.0 * b / my
    if bound == 0 and my < _NSTRIP_SUMS:
        # midpoint rule of (s^2 - x^2)/a^2 on mx elements, closed form (below), summed over
        # the strips with s = a sqrt(q_y): a q_y^(3/2) each, the sum tabulated per strip count
        total = dy * (4.0 / 3.0) * a * STRIP_SUMS[my] * (1.0 + 0.5 / (mx * mx))
        return mu * fn / total if total > 0.0 else 0.0
    total = 0.0
    for j in range(my):
        yj = -b + (j + 0.5) * dy
        s = a * math.sqrt(1.0 - (yj / b) ** 2)
        dx = 2.0 * s / mx
        if bound == 0:
            # midpoint rule of (s^2 - x^2)/a^2 on mx elements, closed form
            total += dy * (4.0 / 3.0) * s ** 3 / (a * a) * (1.0 + 0.5 / (mx * mx))
        else:
            acc = 0.0
            for i in range(mx):
                acc += _bound_at(s - (i + 0.5) * dx, yj, a, b, 1)
            total += dy * dx * acc
    if total <= 0.0:
        return 0.0
    return mu * fn / total


@njit(cache=True, inline="always")
def _advance(px, py, dpx, dpy, g, gold, march):
    """One element of the march from traction ``(px, py)`` (under the bound ``gold`` of the
    previous element) by the increment ``(dpx, dpy)`` to an element with bound ``g``;
    ``march`` 0: Kalker's radial projection in every slipping element, 1: the second-order
    slip march below. Returns (px, py, adhesion).

    Adhesion (``|p + dp| <= g``): ``p + dp``, exact for the linear slip. Slip entered in this
    element: ``p + dp`` projected radially onto the bound (Kalker 1982). Slip continued (``p``
    on the previous bound ``gold``): the traction stays on the bound and, as the element size
    goes to zero, its direction follows ``dtheta/dt = |r| sin(delta) / g`` (``r`` the increment
    per unit length, ``t`` the march coordinate, ``delta`` the angle from the traction to
    ``r``; the limit of the radial projection). The radial projection itself turns the
    traction by ``atan(z sin(delta) / (1 + z cos(delta)))``, ``z = |dp| / |p|``: the rate's
    ``z^2 sin cos`` term is twice the exact one and ``|p| = gold`` is the bound at the step's
    start, both first order in the element size over a slip zone. Here the traction is first
    scaled to the bound at the step's middle, ``gm``, and the increment's part along it halved
    (fully for small ``z``, fading as ``1/(1 + z^2)`` so that a large increment still aligns
    the traction with itself, as the exact solution does) before the projection: the turn is
    ``z sin - z^2 sin cos / 2 + O(z^3)``, the frozen-coefficient solution's, so the march is
    second order (docs/validation/contact.md measures both). The extra work hangs off the
    march's dependency chain except one dot product."""
    qx = px + dpx
    qy = py + dpy
    n2 = qx * qx + qy * qy
    if n2 <= g * g:
        return qx, qy, True
    if march == 1 and gold > 0.0 and px * px + py * py >= gold * gold * (1.0 - 1e-9):
        gm = 0.5 * (g + gold)
        sc = gm / gold
        cc = 0.5 / (gm * gm + dpx * dpx + dpy * dpy)
        Px = px * sc
        Py = py * sc
        t = cc * (dpx * Px + dpy * Py)
        qx = Px + dpx - t * Px
        qy = Py + dpy - t * Py
        n2 = qx * qx + qy * qy
    f = g / math.sqrt(n2) if n2 > 0.0 else 0.0
    return qx * f, qy * f, False


@njit(cache=True, inline="always")
def _bound_g(q, gmax, bound):
    if q <= 0.0:
        return 0.0
    return gmax * q if bound == 0 else gmax * math.sqrt(q)


@njit(cache=True, inline="always")
def _pair_step(i, s, dx, qy, ia2, gmax, bound, dpxa, dpxb, dpy0, dpy1, pxa, pya, pxb, pyb, gold,
               march):
    """Element i of the strips y and -y (half-length s, element dx; ``gold`` the bound of
    element i - 1): the march of :func:`march_strips` for two strips at once. Returns (x, pxa,
    pya, pxb, pyb, g)."""
    x = s - (i + 0.5) * dx
    if i == 0:                       # leading edge to the first centre: half a step
        h = 0.5
        xs = x + 0.25 * dx
    else:                            # centre to centre; slip at the step's middle
        h = 1.0
        xs = x + 0.5 * dx
    dpy = h * (dpy0 + dpy1 * xs)
    g = _bound_g(qy - x * x * ia2, gmax, bound)
    pxa, pya, _ = _advance(pxa, pya, h * dpxa, dpy, g, gold, march)
    pxb, pyb, _ = _advance(pxb, pyb, h * dpxb, dpy, g, gold, march)
    return x, pxa, pya, pxb, pyb, g


@njit(cache=True, inline="always")
def _pair_setup(j, a, b, dy, mx, my, gx, gsx, gy, gsy):
    """Strip j's y, 1 - (y/b)^2, half-length, element size and march increments."""
    yj = -b + (j + 0.5) * dy
    if my < _NSTRIP_ROOTS:
        r = STRIP_ROOTS[my, j]
        qy = r * r
    else:
        qy = 1.0 - (yj / b) ** 2
        r = math.sqrt(qy)
    s = a * r
    dx = (2.0 / mx) * s
    return yj, qy, s, dx, -(gx + gsx * yj) * dx, -(gx - gsx * yj) * dx, -gy * dx, -gsy * dx


@njit(cache=True)   # strict arithmetic: the totals must not depend on the caller
def _adhesion_lead(A, gy, be, al, h2al, s, idx, mx):
    """Number of leading elements of a strip that adhere, from the adhesion solution in closed
    form (parabolic bound): less one, so the march itself tests the last of them.

    Before the first slip the march's tractions are exact integrals of the rigid slip (module
    docstring): with ``u = s - x`` and ``v = s + x``, ``px = -A u`` (``A`` the strip's
    ``dp_x/dx``), ``py = -u (gy + gsy v / 2)``, and the bound is ``k u v``
    (``k = gmax / a^2``). An element adheres when ``|p| <= g``, i.e. (dividing by ``u^2``)
    ``F(v) = al v^2 - be v - (A^2 + gy^2) >= 0`` with ``al = k^2 - gsy^2/4``, ``be = gy gsy``
    (the same for every strip; ``h2al = 1 / (2 al)``). F(0) <= 0, so for a positive ``al`` the
    elements adhere exactly while ``v >= v+``, F's positive root, and ``v = 2s - (i + 1/2) dx``
    falls along the march (``idx = 1 / dx``). Otherwise 0: the march tests every element."""
    if not al > 0.0:
        return 0
    ga = A * A + gy * gy
    rd = math.sqrt(be * be + 4.0 * al * ga)
    vp = (be + rd) * h2al if be >= 0.0 else 2.0 * ga / (rd - be)
    m = min(math.floor((2.0 * s - vp) * idx + 0.5), float(mx))
    if not m > 1.0:
        return 0
    return int(m) - 1


@njit(cache=True)   # strict arithmetic: the totals must not depend on the caller
def _pair_lead(bound, gx, gsx, gy, be, al, h2al, y, s, mx):
    """Leading elements the strips y and -y both adhere on (:func:`_adhesion_lead`); 0 for
    the elliptic bound, whose march tests every element."""
    if bound != 0 or not al > 0.0:
        return 0
    idx = 0.5 * mx / s
    return min(_adhesion_lead(gx + gsx * y, gy, be, al, h2al, s, idx, mx),
               _adhesion_lead(gx - gsx * y, gy, be, al, h2al, s, idx, mx))


@njit(cache=True)   # strict arithmetic: the totals must not depend on the caller
def _lead_bound(n, s, dx, qy, ia2, gmax):
    """The parabolic bound at element n - 1 (0 before the first element)."""
    if n <= 0:
        return 0.0
    x = s - (n - 0.5) * dx
    return gmax * (qy - x * x * ia2)


@njit(cache=True, inline="always")
def _lead_moments(n):
    """Sums over the first ``n`` element centres ``u_i = (i + 1/2)``, in element sizes: of
    ``u``, ``u^2`` and ``u^3``."""
    return n * n / 2.0, n * n * n / 3.0 - n / 12.0, n * n * n * n / 4.0 - n * n / 8.0


@njit(cache=True, inline="always")
def _lead_sums(n, A, gy, gsy, s, dx):
    """:func:`_lead_sums_m` with the moments of ``n`` elements."""
    return _lead_sums_m(n, _lead_moments(n), A, gy, gsy, s, dx)


@njit(cache=True)   # strict arithmetic: the totals must not depend on the caller
def _lead_sums_m(n, mom, A, gy, gsy, s, dx):
    """The adhesion solution's sums over a strip's first ``n`` elements (centres
    ``u_i = s - x_i = (i + 1/2) dx``; ``mom`` = :func:`_lead_moments` of n) and its traction at
    element ``n - 1``: (sum px, sum py, sum x py, px, py); :func:`_adhesion_lead` gives the
    formulas."""
    if n == 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    u1 = dx * mom[0]                                         # sum u_i
    u2 = dx * dx * mom[1]                                    # sum u_i^2
    u3 = dx * dx * dx * mom[2]                               # sum u_i^3
    c = gy + gsy * s
    spy = -c * u1 + 0.5 * gsy * u2
    sxpy = s * spy + c * u2 - 0.5 * gsy * u3
    u = (n - 0.5) * dx
    return -A * u1, spy, sxpy, -A * u, -c * u + 0.5 * gsy * u * u


#: rows of the vectorised march's workspace (:func:`_march_lanes`), each of length my
LANE_ROWS = 11
#: fewest strips the vectorised march takes: with fewer, LLVM's vector loop (four lanes, three
#: interleaved, on AVX2) does not run, and the strips' scalar march is faster (1.3-1.5x at
#: my = 8-11 with 20 elements a strip, on the study scenes' recorded contacts, side by side;
#: from 12 strips on the lanes are 1.2-2x faster there, and 1.9-2.0x at 20x20 and 40x40 on
#: bench_fastsim's contacts)
LANES_MIN_MY = 12


@njit(cache=True, error_model="numpy")   # numpy's error model: no branch per division, so
def _march_lanes(n0, mx, my, bound, gmax, ia2, w):   # LLVM vectorises the loop over strips
    """The march of every strip from element ``n0`` on, the strips side by side (each strip is
    a lane of the inner loop; AVX2 runs four at once), Kalker's radial projection in slip.
    ``w`` holds per strip (rows of length my): 0 s, 1 dx, 2 1 - (y/b)^2, 3 dp_x per element,
    4-5 dp_y's coefficients, 6-7 the traction at element n0 - 1, 8-10 the sums of px, py, x py
    over the elements before n0; the march adds its elements to rows 8-10. Every lane runs
    every element: the adhesion test selects (no branch), so an adhering element costs what a
    slipping one does. The same tractions as :func:`_pair_step` to round-off."""
    S = w[0]
    DX = w[1]
    QY = w[2]
    DPX = w[3]
    DPY0 = w[4]
    DPY1 = w[5]
    PX = w[6]
    PY = w[7]
    SX = w[8]
    SY = w[9]
    SXY = w[10]
    for i in range(n0, mx):
        fi = i + 0.5
        h = 0.5 if i == 0 else 1.0            # leading edge to the first centre: half a step
        c = 0.25 if i == 0 else 0.5           # the slip at the step's middle
        for j in range(my):
            dx = DX[j]
            x = S[j] - fi * dx
            q = QY[j] - x * x * ia2
            if bound == 0:
                g = max(gmax * q, 0.0)
            else:
                g = gmax * math.sqrt(max(q, 0.0))
            qx = PX[j] + h * DPX[j]
            qq = PY[j] + h * (DPY0[j] + DPY1[j] * (x + c * dx))
            n2 = qx * qx + qq * qq
            f = 1.0 if n2 <= g * g else g / math.sqrt(n2)
            px = qx * f
            py = qq * f
            PX[j] = px
            PY[j] = py
            SX[j] += px
            SY[j] += py
            SXY[j] += x * py


@njit(cache=True)   # strict arithmetic: the totals must not depend on the caller
def _lanes_totals(a, b, mx, my, bound, gx, gsx, gy, gsy, gmax, ia2, n0, w):
    """FASTSIM totals by :func:`_march_lanes` in the workspace ``w`` (LANE_ROWS x my): every
    strip's first ``n0`` elements in closed form (they adhere: n0 is the smallest lead of
    :func:`_adhesion_lead`), the rest marched side by side."""
    dy = 2.0 * b / my
    mom = _lead_moments(n0)
    for j in range(my):
        yj, qy, s, dx, dpxa, _dpxb, dpy0, dpy1 = _pair_setup(j, a, b, dy, mx, my, gx, gsx, gy, gsy)
        w[0, j] = s
        w[1, j] = dx
        w[2, j] = qy
        w[3, j] = dpxa
        w[4, j] = dpy0
        w[5, j] = dpy1
        sx, sy, sxy, px, py = _lead_sums_m(n0, mom, gx + gsx * yj, gy, gsy, s, dx)
        w[6, j] = px
        w[7, j] = py
        w[8, j] = sx
        w[9, j] = sy
        w[10, j] = sxy
    _march_lanes(n0, mx, my, bound, gmax, ia2, w)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(my):
        yj = -b + (j + 0.5) * dy
        wj = w[1, j] * dy
        fx += w[8, j] * wj
        fy += w[9, j] * wj
        mz += (w[10, j] - yj * w[8, j]) * wj
    return fx, fy, mz


@njit(cache=True)
def fastsim_totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex):
    """FASTSIM totals (fx, fy, mz) with Kalker's radial projection in slip (the simulation's
    kernel): :func:`fastsim_totals_march` with ``march = 0``."""
    return _totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, 0,
                   np.empty((LANE_ROWS, my)))


@njit(cache=True)
def fastsim_totals_ws(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, w):
    """:func:`fastsim_totals` in the caller's workspace ``w`` (LANE_ROWS x my floats, contents
    irrelevant, overwritten): the same numbers without an allocation per call. A workspace of
    fewer than LANE_ROWS rows or my columns takes the strips' march one by one (the same totals
    to round-off)."""
    return _totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, 0, w)


@njit(cache=True)
def fastsim_totals_march(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, march):
    """FASTSIM totals (fx, fy, mz), rail on wheel, slip march ``march`` (0 Kalker's projection,
    1 second order; :func:`_advance`). Each march is compiled with its constant (inlined), so
    the projection runs exactly the code of :func:`fastsim_totals`."""
    if march == 1:
        return _totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, 1,
                       np.empty((LANE_ROWS, 0)))
    return _totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, 0,
                   np.empty((LANE_ROWS, my)))


@njit(cache=True, inline="always")
def _totals(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, march, w):
    """FASTSIM totals (fx, fy, mz), rail on wheel, slip march ``march`` (:func:`_advance`),
    ``w`` the workspace of march 0. The tractions of :func:`fastsim_map` (tests hold the two
    equal to round-off). With the parabolic bound a strip's leading adhesion zone is summed in
    closed form (:func:`_adhesion_lead`, :func:`_lead_sums`): on the study scenes' own contacts
    60-80 % of the elements adhere from the leading edge.

    March 0 (Kalker's projection) on LANES_MIN_MY strips or more, with a workspace ``w`` of
    LANE_ROWS x my or more: the strips side by side (:func:`_lanes_totals`), from the lead all strips share on. Otherwise strip by strip,
    each from its own lead; strips y and -y
    share their half-length and element size, so they are marched together, two such pairs per
    loop (four dependency chains for the long-latency sqrt and division)."""
    if fn <= 0.0 or mu <= 0.0:
        # without load or friction nothing is transmitted
        return 0.0, 0.0, 0.0
    gx, gsx, gy, gsy = _slip_gains(a, b, fn, xi, eta, phi, mu, G, nu, flex)
    gmax = _bound_scale(a, b, fn, mu, mx, my, bound)
    dy = 2.0 * b / my
    ia2 = 1.0 / (a * a)
    # the closed-form lead's coefficients, common to all strips (_adhesion_lead)
    k = gmax * ia2
    al = k * k - 0.25 * gsy * gsy
    be = gy * gsy
    h2al = 0.5 / al if al > 0.0 else 0.0
    npair = (my + 1) // 2
    if march == 0 and my >= LANES_MIN_MY and w.shape[0] >= LANE_ROWS and w.shape[1] >= my:
        # every strip's first n0 elements adhere, n0 the outermost pair's lead: a strip's lead
        # shrinks with |dp_x/dx| = |gx + gsx y| and grows with its half-length, and the
        # outermost strips have the largest |y| and the smallest half-length
        y0, _q, s0, _d, _pa, _pb, _p0, _p1 = _pair_setup(0, a, b, dy, mx, my, gx, gsx, gy, gsy)
        n0 = _pair_lead(bound, gx, gsx, gy, be, al, h2al, y0, s0, mx)
        return _lanes_totals(a, b, mx, my, bound, gx, gsx, gy, gsy, gmax, ia2, n0, w)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    odd = my % 2 == 1                        # the middle strip of an odd count has no partner
    j = 0
    while j < npair:
        # pairs j and k = j + 1 together, unless k is the last one or the unpartnered middle
        two = j + 1 < npair and not (odd and j + 1 == npair - 1)
        k = j + 1 if two else j
        yj, qy, s, dx, dpxa, dpxb, dpy0, dpy1 = _pair_setup(j, a, b, dy, mx, my, gx, gsx, gy, gsy)
        yk, qk, sk, dxk, epxa, epxb, epy0, epy1 = _pair_setup(k, a, b, dy, mx, my, gx, gsx, gy, gsy)
        # each pair's leading adhesion in closed form (parabolic bound), then the march
        i0 = _pair_lead(bound, gx, gsx, gy, be, al, h2al, yj, s, mx)
        i1 = _pair_lead(bound, gx, gsx, gy, be, al, h2al, yk, sk, mx) if two else mx
        sxa, sya, sxy, pxa, pya = _lead_sums(i0, gx + gsx * yj, gy, gsy, s, dx)
        sxb, syb, _sxy, pxb, pyb = _lead_sums(i0, gx - gsx * yj, gy, gsy, s, dx)
        sxy += _sxy
        txa, tya, txy, rxa, rya = _lead_sums(i1, gx + gsx * yk, gy, gsy, sk, dxk)
        txb, tyb, _txy, rxb, ryb = _lead_sums(i1, gx - gsx * yk, gy, gsy, sk, dxk)
        txy += _txy
        ga = _lead_bound(i0, s, dx, qy, ia2, gmax)
        gk = _lead_bound(i1, sk, dxk, qk, ia2, gmax)
        for i in range(min(i0, i1), mx):
            if i >= i0:
                x, pxa, pya, pxb, pyb, ga = _pair_step(i, s, dx, qy, ia2, gmax, bound, dpxa, dpxb,
                                                       dpy0, dpy1, pxa, pya, pxb, pyb, ga, march)
                sxa += pxa
                sya += pya
                sxb += pxb
                syb += pyb
                sxy += x * (pya + pyb)
            if i >= i1:
                xk, rxa, rya, rxb, ryb, gk = _pair_step(i, sk, dxk, qk, ia2, gmax, bound, epxa, epxb,
                                                        epy0, epy1, rxa, rya, rxb, ryb, gk, march)
                txa += rxa
                tya += rya
                txb += rxb
                tyb += ryb
                txy += xk * (rya + ryb)
        da = dx * dy
        if odd and j == npair - 1:
            fx += sxa * da
            fy += sya * da
            mz += (0.5 * sxy - yj * sxa) * da
        else:
            fx += (sxa + sxb) * da
            fy += (sya + syb) * da
            mz += (sxy - yj * sxa + yj * sxb) * da
        if two:
            da = dxk * dy
            fx += (txa + txb) * da
            fy += (tya + tyb) * da
            mz += (txy - yk * txa + yk * txb) * da
            j += 2
        else:
            j += 1
    return fx, fy, mz


@njit(cache=True)
def march_strips(yj, lj, pk, dy, gx, gy, gs, mu, mx, shape, write, xc, yc, pxc, pyc, pnc, stick):
    """:func:`march_strips_m` with Kalker's radial projection (``march = 0``)."""
    return march_strips_m(yj, lj, pk, dy, gx, gy, gs, mu, mx, shape, write, xc, yc, pxc, pyc, pnc,
                          stick, 0)


@njit(cache=True)
def march_strips_m(yj, lj, pk, dy, gx, gy, gs, mu, mx, shape, write, xc, yc, pxc, pyc, pnc, stick,
                   march):
    """The FASTSIM march over strips of any outline (the one loop behind :func:`fastsim_map`
    and the non-Hertzian strip methods of :mod:`wheelrail.nonhertz`).

    Strip ``j`` (width ``dy``) lies at ``y = yj[j]`` and spans ``x`` in ``[-lj[j], lj[j]]``
    with pressure ``pk[j] * (1 - x^2/l^2)`` (``shape=0``, parabolic) or
    ``pk[j] * sqrt(1 - x^2/l^2)`` (``shape=1``, semi-elliptic); the bound is ``mu * pn``.
    The traction grows as ``dp_x/dx = gx[j]``, ``dp_y/dx = gy[j] + gs[j] x`` from zero at the
    leading edge (marching towards -x: ``p -= dx (...)``). ``mx`` elements per strip; the march
    of the module docstring. With ``write`` the (mx, my) maps are filled in place (element
    centres, tractions, pressure, ``stick`` where the element adheres under a positive bound).
    Returns the totals (fx, fy, mz), mz about the origin of (x, y)."""
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(yj.size):
        l = lj[j]
        y = yj[j]
        if l <= 0.0:
            if write:
                for i in range(mx):
                    xc[i, j] = 0.0
                    yc[i, j] = y
                    pxc[i, j] = 0.0
                    pyc[i, j] = 0.0
                    pnc[i, j] = 0.0
                    stick[i, j] = False
            continue
        dx = 2.0 * l / mx
        dpx = -gx[j] * dx
        px = 0.0
        py = 0.0
        sx = 0.0
        sy = 0.0
        sxy = 0.0
        gold = 0.0
        for i in range(mx):
            x = l - (i + 0.5) * dx
            h = 0.5 if i == 0 else 1.0          # leading edge to the first centre: half a step
            xs = x + 0.5 * h * dx               # middle of this step: exact for linear slip
            q = 1.0 - (x / l) ** 2
            if q <= 0.0:
                p = 0.0
            elif shape == 0:
                p = pk[j] * q
            else:
                p = pk[j] * math.sqrt(q)
            g = mu * p
            px, py, adh = _advance(px, py, h * dpx, -h * (gy[j] + gs[j] * xs) * dx, g, gold, march)
            gold = g
            if write:
                xc[i, j] = x
                yc[i, j] = y
                pxc[i, j] = px
                pyc[i, j] = py
                pnc[i, j] = p
                stick[i, j] = adh and g > 0.0
            sx += px
            sy += py
            sxy += x * py
        w = dx * dy
        fx += sx * w
        fy += sy * w
        mz += (sxy - y * sx) * w
    return fx, fy, mz


@njit(cache=True)
def fastsim_map(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex,
                xc, yc, pxc, pyc, pnc, stick):
    """:func:`fastsim_map_m` with Kalker's radial projection (``march = 0``)."""
    return fastsim_map_m(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, 0,
                         xc, yc, pxc, pyc, pnc, stick)


@njit(cache=True)
def fastsim_map_m(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, march,
                  xc, yc, pxc, pyc, pnc, stick):
    """FASTSIM with per-element output arrays of shape (mx, my), filled in place: element
    centres ``xc, yc``, tractions ``pxc, pyc``, the bound's pressure ``pnc`` (bound / mu) and
    ``stick`` (True where the element adheres). Returns the totals (fx, fy, mz) as
    :func:`fastsim_totals` does (tests hold the two together)."""
    dy = 2.0 * b / my
    pscale = _bound_scale(a, b, fn, 1.0, mx, my, bound) if fn > 0.0 else 0.0
    gx = np.zeros(my)
    gy = np.zeros(my)
    gs = np.zeros(my)
    yj = np.empty(my)
    lj = np.empty(my)
    pk = np.empty(my)
    if fn > 0.0 and mu > 0.0:
        cx, csx, cy, csy = _slip_gains(a, b, fn, xi, eta, phi, mu, G, nu, flex)
    else:
        cx = csx = cy = csy = 0.0
    for j in range(my):
        yj[j] = -b + (j + 0.5) * dy
        qy = 1.0 - (yj[j] / b) ** 2
        lj[j] = a * math.sqrt(qy)
        # the bound of the ellipse restricted to strip j, as a shape along x
        pk[j] = pscale * (qy if bound == 0 else math.sqrt(qy))
        gx[j] = cx + csx * yj[j]
        gy[j] = cy
        gs[j] = csy
    return march_strips_m(yj, lj, pk, dy, gx, gy, gs, mu, mx, bound, True,
                          xc, yc, pxc, pyc, pnc, stick, march)


@njit(cache=True)
def fastsim_batch(a, b, fn, xi, eta, phi, mu, G, nu, mx, my, bound, flex, out, march=0):
    """Totals for arrays of cases (1-D, equal length); out has shape (n, 3)."""
    w = np.empty((LANE_ROWS, my))
    for k in range(a.size):
        if march == 0:
            f = fastsim_totals_ws(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu[k], G, nu,
                                  mx, my, bound, flex, w)
        else:
            f = fastsim_totals_march(a[k], b[k], fn[k], xi[k], eta[k], phi[k], mu[k], G, nu,
                                     mx, my, bound, flex, march)
        out[k, 0] = f[0]
        out[k, 1] = f[1]
        out[k, 2] = f[2]
    return out
