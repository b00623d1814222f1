"""The public nopython kernels of :mod:`wheelrail`, for code that calls them from its own numba
kernels (a simulator's force callback, benchmarks), and the one table of creep-force methods.

Contact table (:mod:`wheelrail.tables`): the field indices ``F_*`` of a tabulated contact point
and ``P_*`` of the rigid-contact pose, :func:`lookup` (interpolation at a lateral displacement),
:func:`penetration` (normal approach of an actual pose against the rigid-contact pose) and
:func:`yaw_lead`, each also from the angles' cosines and sines (:func:`penetration_cs`,
:func:`yaw_lead_cs`).

Normal contact: :func:`hertz_ab` (Hertz semi-axes and approach), :func:`hertz_curvatures`.

Tangential contact, totals ``(fx, fy, mz)`` rail on wheel (docs/conventions.md):
:func:`linear_totals` (Kalker's linear theory), :func:`fastsim_totals` (FASTSIM, parabolic or
elliptic traction bound, three, one or blended flexibilities; :func:`fastsim_totals_ws` the same
in a caller's workspace of :data:`LANE_ROWS` x my floats; :func:`fastsim_totals_march` with
a choice of slip march), :func:`polach_totals` (Polach),
:func:`fastrip_totals` (FaStrip), :func:`exact_totals` and, with a per-contact workspace (warm start),
:func:`exact_totals_ws` (Kalker's exact theory; :func:`workspace_shape`, :func:`new_workspace`,
:data:`TOTALS_MEMORY`), :func:`exact_table_totals` (the exact theory tabulated; its leading
arguments are the table's arrays, :meth:`wheelrail.exact_table.ExactTable.arrays`), the non-Hertzian :func:`equivalent_totals_nb` and
:func:`stripes_totals_nb`, with :data:`EPSILON_KP` their virtual-penetration factor.

:data:`CREEP_METHODS` is the one table of creep-force methods: name, the integer id nopython
callers dispatch on (also ``M_*``), the totals kernel, and the :mod:`wheelrail` module that
registers the method's Python entry with :func:`wheelrail.creep.register_method`.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

from ._fastrip_kernels import fastrip_totals
from ._fastsim_kernels import LANE_ROWS, fastsim_totals, fastsim_totals_march, fastsim_totals_ws
from ._hertz_kernels import curvatures as hertz_curvatures
from ._hertz_kernels import hertz_ab
from ._kalker_kernels import linear_totals
from ._polach_kernels import polach_totals
from ._table_kernels import (F_A, F_B, F_BRANCH, F_DR, F_GAMMA, F_GAP, F_YR, F_YW, F_ZR, F_ZW,
                             GAP_ABSENT, GAP_PRESENT, GAP_TOUCH, NFIELD, NPOSE, P_ROLL0, P_Z0,
                             lookup, penetration, penetration_cs, yaw_lead, yaw_lead_cs)
from .exact._hertz_contact import (TOTALS_MEMORY, exact_totals, exact_totals_ws, hertz_grid,
                                   solve_hertz_nb)
from .exact._influence_kernels import kernel_tables
from .exact._normal_kernels import norm_solve
from .exact._workspace import new_workspace, workspace_shape
from .exact_table._kernels import exact_table_totals
from .nonhertz._common import EPSILON_KP
from .nonhertz._kernels import equivalent_totals_nb, stripes_totals_nb
from .nonhertz.table import METHOD_IDS as _GAP_METHOD_IDS


class CreepMethod(NamedTuple):
    """One creep-force method: ``name`` (as :func:`wheelrail.creep_forces` and scenario files
    spell it), ``id`` (what nopython callers dispatch on), ``kernel`` (its totals kernel; None:
    no tangential force) and ``module`` (the :mod:`wheelrail` submodule registering its Python
    entry; None: no Python entry)."""

    name: str
    id: int
    kernel: Callable | None
    module: str | None


#: The creep-force methods; ``fastsim`` and ``fastsim-elliptic`` share a kernel, whose argument
#: ``bound`` (0 parabolic, 1 elliptic) selects the traction bound; ``fastsim-modified`` is
#: :func:`fastsim_totals_march` with the elliptic bound, blended flexibilities and the
#: second-order march (``bound, flex, march = 1, 2, 1``).
CREEP_METHODS = (
    CreepMethod("none", 0, None, None),
    CreepMethod("linear", 1, linear_totals, "kalker"),
    CreepMethod("fastsim", 2, fastsim_totals, "fastsim"),
    CreepMethod("fastsim-elliptic", 3, fastsim_totals, "fastsim"),
    CreepMethod("exact", 4, exact_totals, "exact"),
    CreepMethod("exact-table", 5, exact_table_totals, "exact_table"),
    CreepMethod("fastsim-modified", 6, fastsim_totals_march, "fastsim"),
    CreepMethod("polach", 7, polach_totals, "polach"),
    CreepMethod("fastrip", 8, fastrip_totals, "fastrip"),
)


#: method name -> id
METHOD_IDS = {m.name: m.id for m in CREEP_METHODS}
#: method names, in the table's order
METHOD_NAMES = tuple(METHOD_IDS)
M_NONE = METHOD_IDS["none"]
M_LINEAR = METHOD_IDS["linear"]
M_FASTSIM = METHOD_IDS["fastsim"]
M_FASTSIM_ELLIPTIC = METHOD_IDS["fastsim-elliptic"]
M_EXACT = METHOD_IDS["exact"]
M_EXACT_TABLE = METHOD_IDS["exact-table"]
M_FASTSIM_MODIFIED = METHOD_IDS["fastsim-modified"]
M_POLACH = METHOD_IDS["polach"]
M_FASTRIP = METHOD_IDS["fastrip"]
#: :func:`fastsim_totals_march`'s (bound, flex, march) codes of ``fastsim-modified``: elliptic
#: bound, blended flexibilities, second-order march (:mod:`wheelrail.fastsim` names the codes)
FASTSIM_MODIFIED_CODES = (1, 2, 1)

#: The normal-contact models, name -> id: "hertz" (0, Hertz on the contact table's curvatures)
#: or a non-Hertzian method on the tabulated undeformed gaps (:mod:`wheelrail.nonhertz.table`),
#: which then gives the tangential forces too (its FASTSIM strips)
CONTACT_IDS = {"hertz": 0, **_GAP_METHOD_IDS}

__all__ = ["CreepMethod", "CREEP_METHODS", "METHOD_IDS", "METHOD_NAMES", "CONTACT_IDS", "M_NONE", "M_LINEAR",
           "M_FASTSIM", "M_FASTSIM_ELLIPTIC", "M_EXACT", "M_EXACT_TABLE", "M_FASTSIM_MODIFIED",
           "M_POLACH", "M_FASTRIP", "FASTSIM_MODIFIED_CODES",
           "F_A", "F_B", "F_BRANCH", "F_DR", "F_GAMMA", "F_GAP", "F_YR", "F_YW", "F_ZR", "F_ZW",
           "GAP_ABSENT", "GAP_PRESENT", "GAP_TOUCH",
           "NFIELD", "NPOSE", "P_ROLL0", "P_Z0", "lookup", "penetration", "penetration_cs", "yaw_lead",
           "yaw_lead_cs",
           "hertz_ab", "hertz_curvatures", "linear_totals", "fastsim_totals", "fastsim_totals_ws", "LANE_ROWS", "fastsim_totals_march", "polach_totals",
           "fastrip_totals",
           "TOTALS_MEMORY", "exact_totals", "exact_totals_ws", "workspace_shape", "new_workspace",
           "hertz_grid", "kernel_tables", "norm_solve", "solve_hertz_nb",
           "EPSILON_KP", "equivalent_totals_nb", "stripes_totals_nb", "exact_table_totals"]
