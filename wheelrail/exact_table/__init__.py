"""Kalker's exact theory of steady rolling on a Hertzian ellipse, tabulated (method
``"exact-table"``), after Kalker's idea of a table in similarity variables (USETAB).

Similarity: for two bodies of one material, the normalised totals
``F = (Fx / (mu fn), Fy / (mu fn), Mz / (mu fn sqrt(ab)))`` of the exact theory depend only on
``a/b``, Poisson's ratio and the scaled creepages

    xi' = C11 G ab xi / (3 mu fn),  eta' = C22 G ab eta / (3 mu fn),
    phi' = C_phi G (ab)^(3/2) phi / (3 mu fn),  C_phi = sqrt(C23^2 + C33^2)

(C11, C22, C23, C33: Kalker's creepage coefficients at that a/b and nu, computed by
:mod:`wheelrail.linear_theory`), with which the linear theory reads ``Fx = -3 xi'``,
``Fy = -3 (eta' + (C23/C_phi) phi')``, ``Mz = 3 (C23/C22) eta' - 3 (C33/C_phi) phi'``: full
sliding of pure longitudinal creepage sets in at ``xi' = 1``, and no force changes faster than
about 3 per unit of any scaled creepage, at any a/b.

Table coordinates: ``ln(a/b)``; the magnitude ``r = |(xi', eta', phi')|`` compressed to
``t = r / (1 + r)`` in [0, 1], so that no creepage is out of range; the direction angles
``theta = atan2(eta', xi')`` and ``beta = atan2(phi', hypot(xi', eta'))`` on the quarter sphere
``xi' >= 0, eta' >= 0`` (the rest follows from two symmetries of the Hertzian problem,
:func:`wheelrail.exact_table.spline.fold`, checked against the solver in the tests). Nodes hold
``Q = F / t``: at ``t = 0`` the linear theory (so that the small-creepage limit is the linear
theory's up to the interpolation in a/b and direction), at ``t = 1`` full sliding, in between
exact solves extrapolated from two grids (:mod:`wheelrail.exact_table.build`). The interpolant is
a tensor-product cubic B-spline (:mod:`wheelrail.exact_table.spline`): continuous second
derivatives, so a linearisation of the forces is well defined everywhere except at zero
creepage (where the forces are the linear theory's, as the linear theory itself).

Outside the table's a/b range, or for another Poisson's ratio than the table's, the method
raises ``ValueError`` naming the value and the range (the nopython kernel returns NaN); tables
for other nu: ``python -m wheelrail.exact_table build --nu NU --out FILE``, then pass
``table=FILE``. Validation record: docs/validation/exact_table.md.
"""
from __future__ import annotations

import math
import pathlib

import numpy as np

from .. import _checks
from ..creep import CreepInput, CreepResult, register_method
from . import _kernels as _k
from .spline import fit, fit_1d, torus_knots

__all__ = ["ExactTable", "load", "DATA_DIR", "SHIPPED"]

#: folder of the shipped tables
DATA_DIR = pathlib.Path(__file__).parent / "data"
#: shipped tables, Poisson's ratio -> file name in :data:`DATA_DIR`
SHIPPED = {0.28: "exact_table_nu0.28.npz"}


class ExactTable:
    """A table (node values and their spline) read from the arrays of
    :func:`wheelrail.exact_table.build.build` or a saved ``.npz``."""

    def __init__(self, arrays, source: str = ""):
        self.source = source
        from .build import FORMAT
        if int(arrays.get("format", -1)) != FORMAT:
            raise ValueError(f"table {source!r}: format {int(arrays.get('format', -1))}, this "
                             f"version reads format {FORMAT}: rebuild it (python -m "
                             "wheelrail.exact_table build)")
        self.nu = float(arrays["nu"])
        self.ab = np.asarray(arrays["ab"], dtype=float)
        self.Q = np.asarray(arrays["Q"], dtype=float)
        #: the beta nodes (rad, ascending in [-pi/2, pi/2]; build.beta_nodes)
        self.beta = np.asarray(arrays["beta"], dtype=float)
        self.C = np.asarray(arrays["C"], dtype=float)
        mesh = np.asarray(arrays["mesh"], dtype=int)
        if mesh.shape not in ((), self.ab.shape):
            raise ValueError(f"table {source!r}: mesh must be one grid or one per a/b node "
                             f"({self.ab.size}), got shape {mesh.shape}")
        #: coarse grid n of the n/2n extrapolated solves behind each a/b node's values
        self.mesh = np.broadcast_to(mesh, self.ab.shape).copy()
        self.info = {k: arrays[k].item() for k in ("missed", "solves", "seconds") if k in arrays}
        nab, nt, nth, nbe, _ = self.Q.shape
        if self.ab.shape != (nab,) or self.C.shape != (nab, 4) or self.beta.shape != (nbe,) \
                or not np.isfinite(self.Q).all():
            raise ValueError(f"table {source!r}: inconsistent or non-finite arrays")
        l = np.log(self.ab)
        dl = (l[-1] - l[0]) / (nab - 1)
        if not np.allclose(np.diff(l), dl, rtol=1e-9):
            raise ValueError(f"table {source!r}: a/b nodes must be log-uniform")
        self.coef = fit(self.Q, self.beta)
        cs = np.column_stack([self.C[:, 0], self.C[:, 1], np.hypot(self.C[:, 2], self.C[:, 3])])
        self.ccoef = np.ascontiguousarray(fit_1d(cs))
        K = torus_knots(self.beta)
        knots = np.concatenate([K[-2:] - 2.0 * math.pi, self.beta, K[nbe:nbe + 2]])
        self.meta = np.concatenate([[self.nu, l[0], dl, nab, nt, nth, nbe], knots])
        assert self.meta.size == _k.NMETA + nbe + 4

    @classmethod
    def from_file(cls, path) -> "ExactTable":
        with np.load(path) as z:
            return cls({k: z[k] for k in z.files}, source=str(path))

    @property
    def ab_range(self) -> tuple[float, float]:
        return float(self.ab[0]), float(self.ab[-1])

    @property
    def shape(self) -> tuple[int, ...]:
        """Node counts (a/b, t, theta, beta)."""
        return self.Q.shape[:4]

    def arrays(self):
        """(coef, ccoef, meta): the leading arguments of
        :func:`wheelrail.exact_table._kernels.exact_table_totals`."""
        return self.coef, self.ccoef, self.meta

    def check(self, a, b, nu) -> None:
        """Raise ValueError when a/b or nu are not the table's."""
        lo, hi = self.ab_range
        g = a / b
        if not (lo * (1 - 1e-9) <= g <= hi * (1 + 1e-9)):
            raise ValueError(f"a/b must be in [{lo:g}, {hi:g}] (the table's range, "
                             f"{self.source}), got {g!r}")
        if abs(nu - self.nu) > 1e-9:
            raise ValueError(f"nu = {nu!r}: this table is for nu = {self.nu} ({self.source}); "
                             "build one with `python -m wheelrail.exact_table build --nu NU "
                             "--out FILE` and pass table=FILE")

    def totals(self, a, b, fn, xi, eta, phi, mu, G, nu):
        """(fx, fy, mz) in N, N·m (checked inputs: :meth:`check`)."""
        self.check(a, b, nu)
        return _k.exact_table_totals(self.coef, self.ccoef, self.meta, a, b, fn, xi, eta, phi,
                                     mu, G, nu)


_LOADED: dict = {}


def load(table=None, nu: float = 0.28) -> ExactTable:
    """The table in file ``table`` (a path, or an :class:`ExactTable` returned as it is), or
    else the shipped table for ``nu`` (ValueError naming the shipped ones if there is none)."""
    if isinstance(table, ExactTable):
        return table
    if table is None:
        name = next((f for v, f in SHIPPED.items() if abs(v - nu) <= 1e-9), None)
        if name is None:
            raise ValueError(f"nu = {nu!r}: tables are shipped for nu in {sorted(SHIPPED)}; "
                             "build one with `python -m wheelrail.exact_table build --nu NU "
                             "--out FILE` and pass table=FILE")
        table = DATA_DIR / name
    key = str(pathlib.Path(table).resolve())
    t = _LOADED.get(key)
    if t is None:
        t = _LOADED[key] = ExactTable.from_file(table)
    return t


def _table_method(inp: CreepInput, grid, **options) -> CreepResult:
    bad = set(options) - {"table"}
    if bad:
        raise ValueError(f"method 'exact-table' takes the option 'table' only, got {sorted(bad)}")
    tab = load(options.get("table"), inp.nu)
    fx, fy, mz = tab.totals(inp.a, inp.b, inp.fn, inp.xi, inp.eta, inp.phi, inp.mu, inp.G,
                            inp.nu)
    return CreepResult(fx=float(fx), fy=float(fy), mz=float(mz), method="exact-table",
                       inputs=inp, extra={"table": tab.source})


register_method("exact-table", _table_method,
                "Kalker's exact theory tabulated in similarity variables (Hertzian contacts, "
                "a/b 0.05-20, shipped for nu = 0.28): cubic B-spline of extrapolated exact "
                "solves", saturates=True)
