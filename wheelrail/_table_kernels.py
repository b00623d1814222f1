"""Numba kernels reading a wheel-rail contact table (see :mod:`wheelrail.tables` for the format).

Plain arrays only, ``@njit(cache=True)``, no allocation per call: callable from other njit code
and from a numba ``cfunc`` (the MuJoCo force callback in ``sim/``).

Field indices into ``data[s, k, f, i]`` (side ``s``, contact ``k``, field ``f``, grid node ``i``)
and ``pose[p, i]`` are the module constants below; :mod:`wheelrail.tables` documents each one.
"""
from __future__ import annotations

import math

from numba import njit

# per-contact fields: data[s, k, F_*, i]
F_DR = 0      # rolling radius minus the table's nominal r0 (m)
F_GAMMA = 1   # contact angle (rad), conventions.md sign: >0 when the normal leans to the track centre
F_YW = 2      # contact point on the wheel, lateral, relative to the wheelset centre, track axes (m)
F_ZW = 3      # contact point on the wheel, vertical, relative to the wheelset centre, track axes (m)
F_YR = 4      # contact point on the rail, lateral, track coordinates (m)
F_ZR = 5      # contact point on the rail, vertical, track coordinates (m)
F_A = 6       # relative curvature A (x-z plane, rolling direction), 1/m
F_B = 7       # relative curvature B (y-z plane, lateral), 1/m
F_GAP = 8     # normal gap at the rigid-contact pose (m): 0 touching, >0 not touching, GAP_ABSENT
F_BRANCH = 9  # id (a whole number) of the continuous branch of contact points this value belongs to
NFIELD = 10
# per-y pose: pose[P_*, i]
P_ROLL0 = 0   # wheelset roll (rad, about +X) of the rigid-contact pose
P_Z0 = 1      # height of the wheelset centre (axle) above the top-of-rail plane (m)
NPOSE = 2

GAP_ABSENT = 1.0          # sentinel gap (m) where a second contact point does not exist
GAP_PRESENT = 0.5 * GAP_ABSENT   # a point exists where its gap is below this (absent: >= it)
GAP_TOUCH = 1e-6          # a point touches at the rigid-contact pose where its gap is <= this (m)


@njit(cache=True)
def lookup(y0, dy, data, pose, y, out, out_pose):
    """Interpolate the table at lateral displacement ``y`` (m).

    ``out[s, k, f]`` (shape (2, 2, NFIELD)) and ``out_pose[p]`` (shape (NPOSE,)) are filled.
    Linear interpolation between the two bracketing nodes of the uniform grid
    ``y_i = y0 + i*dy``. A contact point present at only one of the two bracketing nodes, or
    belonging to different branches there (``F_BRANCH``), is returned exactly as at the nearer
    node (absent if that one is absent), so values of different contact branches are never
    blended. Outside the grid the end node is used and
    the return value is 1 (else 0).
    """
    n = data.shape[3]
    t = (y - y0) / dy
    status = 0
    if t < 0.0:
        t = 0.0
        status = 1
    elif t > n - 1:
        t = n - 1.0
        status = 1
    i = int(math.floor(t))
    if i > n - 2:
        i = n - 2
    w = t - i
    w0 = 1.0 - w
    for p in range(pose.shape[0]):
        out_pose[p] = w0 * pose[p, i] + w * pose[p, i + 1]
    for s in range(2):
        for k in range(2):
            g0 = data[s, k, F_GAP, i]
            g1 = data[s, k, F_GAP, i + 1]
            a0 = g0 >= GAP_PRESENT
            a1 = g1 >= GAP_PRESENT
            if a0 or a1 or data[s, k, F_BRANCH, i] != data[s, k, F_BRANCH, i + 1]:
                # present at one node only, or a different branch (a contact appearing,
                # vanishing or jumping): take the nearer node as it is, never blend
                j = i if w < 0.5 else i + 1
                for f in range(NFIELD):
                    out[s, k, f] = data[s, k, f, j]
            else:
                for f in range(NFIELD):
                    out[s, k, f] = w0 * data[s, k, f, i] + w * data[s, k, f, i + 1]
    return status


@njit(cache=True)
def penetration(s, gap, gamma, yw, zw, z0, roll0, z, roll):
    """Linearised normal penetration (m, >0 = overlap) of one contact at a pose (z, roll).

    The table gives the contact at the rigid-contact pose (z0, roll0) for the wheelset's
    lateral displacement y. Moving the wheelset rigidly by dz = z - z0 and droll = roll - roll0
    moves the wheel's contact point by d = (dY, dZ) = (-zw*droll, dz + yw*droll); the
    penetration grows by -n.d with the contact normal (rail into wheel)
    n = (-sin(gamma), cos(gamma)) on the left wheel (s = 0) and (+sin(gamma), cos(gamma)) on
    the right wheel (s = 1). Hence

        delta = -gap + (z0 - z) cos(gamma) - droll * (yw cos(gamma) + zw sin(gamma))   (s = 0)
        delta = -gap + (z0 - z) cos(gamma) - droll * (yw cos(gamma) - zw sin(gamma))   (s = 1)

    Valid for |dz|, |droll * l0| small against the profile curvature radii (micrometres to
    a fraction of a millimetre: the elastic approach), which is what the force law needs.
    """
    return penetration_cs(s, gap, math.cos(gamma), math.sin(gamma), yw, zw, z0, roll0, z, roll)


@njit(cache=True, inline="always")
def penetration_cs(s, gap, c, sn, yw, zw, z0, roll0, z, roll):
    """:func:`penetration` with the contact angle given by its cosine ``c`` and sine ``sn``."""
    ny = -sn if s == 0 else sn
    dth = roll - roll0
    dz = z - z0
    return -gap + ny * zw * dth - c * (dz + yw * dth)


@njit(cache=True)
def yaw_lead(s, r, gamma, roll, psi):
    """Longitudinal shift (m, along track X) of the contact point caused by a small yaw ``psi``.

    A yawed wheel touches the (prismatic) rail where its surface normal is perpendicular to X,
    which is not the lowest point of its circle: the point moves along the circle by an angle
    ``alpha``. The wheel's normal at the contact, in the wheelset frame, is tilted by the profile's
    slope ``delta_w`` (``gamma - roll`` left, ``gamma + roll`` right) and turns with ``alpha``
    about the axle; the wheelset's orientation is yaw after roll (``R = Rz(psi) Rx(roll)``, the
    axle direction the force callback reads), so the normal's X component is, to first order in
    ``psi``, ``cos(delta_w) alpha -+ psi sin(gamma)`` with ``gamma`` the contact angle in the track
    frame (the roll has already turned ``delta_w`` into ``gamma``). It vanishes for
    ``x_lead = r alpha = +r psi sin(gamma) / cos(delta_w)`` on the left wheel (s = 0) and
    ``-r psi sin(gamma) / cos(delta_w)`` on the right (s = 1). (``r tan(delta_w) psi``, the
    rule for an unrolled wheelset, misses ``r psi roll``: 12 um at psi = 4 mrad on a wheelset
    rolled by 6 mrad near the flange, and a normal velocity ``V psi roll`` in steady yaw.) The
    contact point is then at ``X = -yw * psi + x_lead`` relative to the wheelset centre
    (``-yw psi`` being the yawed axle). First order in ``psi``: its odd part in ``psi`` agrees
    with the exact yawed contact search of :mod:`wheelrail.geometry` (itself within 0.06 mm of
    CONTACT's XCP in the Manchester benchmark) to 0.2 um at 0.5 mrad, and the whole shift to
    2 % + 20 um up to 20 mrad (tests/wheelrail/test_tables.py).
    """
    return yaw_lead_cs(s, r, math.cos(gamma), math.sin(gamma), math.cos(roll), math.sin(roll), psi)


@njit(cache=True, inline="always")
def yaw_lead_cs(s, r, cg, sg, cr, sr, psi):
    """:func:`yaw_lead` from the cosines and sines of the contact angle (``cg``, ``sg``) and of
    the roll (``cr``, ``sr``): ``cos(gamma -+ roll) = cg cr +- sg sr``."""
    if s == 0:
        return r * sg / (cg * cr + sg * sr) * psi
    return -r * sg / (cg * cr - sg * sr) * psi
