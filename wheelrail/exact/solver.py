"""Kalker's exact (variational) theory on a grid: normal problem NORM, steady rolling TANG.

Public objects: :class:`Grid`, :class:`ExactSolver` with :meth:`ExactSolver.solve_normal`,
:meth:`ExactSolver.solve_tangential` and :meth:`ExactSolver.solve_hertz`; results
:class:`NormalResult`, :class:`TangentialResult`; :class:`ConvergenceError`.

Model (Kalker 1990, *Three-dimensional elastic bodies in rolling contact*, ch. 5; the reference
study, eqs. (3), (10), (11)): two elastic half-spaces of the same material (so normal and
tangential problems decouple), piecewise-constant tractions on an ``mx x my`` grid of
rectangles, displacement differences by the rectangle-integrated Boussinesq/Cerutti
coefficients (:mod:`wheelrail.exact.influence`), slip in steady rolling per unit rolling
distance ``s = w - du/dx`` with ``w = (xi - phi y, eta + phi x)`` (docs/conventions.md) and
the first-order upwind difference of CONTACT. Coulomb friction ``|p| <= mu pn``.
Tractions are those of the rail on the wheel (body 1), SI units throughout.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import _checks
from ..creep import E_STEEL, NU_STEEL
from .._hertz_kernels import curvatures as hertz_curvatures
from ._hertz_contact import hertz_grid
from ._influence_kernels import kernel_tables
from ._normal_kernels import norm_solve
from ._tangential_kernels import tang_steady_ws
from ._workspace import new_workspace

#: Upstream offset (in elements) of the spin term of the rigid slip, CONTACT's default facphi.
SPIN_SHIFT = 1.0 / 6.0


class ConvergenceError(RuntimeError):
    """An iterative solver did not reach its tolerance; ``.result`` holds the last iterate."""

    def __init__(self, msg, result=None):
        super().__init__(msg)
        self.result = result


@dataclass(frozen=True)
class Grid:
    """Uniform grid of ``mx x my`` rectangles of ``dx x dy``; element (0, 0) centred at (x0, y0).

    Arrays on the grid have shape ``(mx, my)``; the first index runs along the rolling
    direction x (the leading edge is at the largest x).
    """

    mx: int
    my: int
    dx: float
    dy: float
    x0: float
    y0: float

    def __post_init__(self):
        _checks.grid((self.mx, self.my))
        _checks.positive("dx", self.dx, "m")
        _checks.positive("dy", self.dy, "m")
        _checks.finite("x0", self.x0)
        _checks.finite("y0", self.y0)

    @classmethod
    def around_ellipse(cls, a: float, b: float, mx: int, my: int, margin: float = 0.1) -> "Grid":
        """Grid over the box ``[-(1+margin) a, (1+margin) a] x [-(1+margin) b, (1+margin) b]``."""
        a = _checks.positive("a", a, "m")
        b = _checks.positive("b", b, "m")
        margin = _checks.in_range("margin", margin, 0.0, 10.0)
        mx, my = _checks.grid((mx, my))
        dx, dy, x0, y0 = hertz_grid(a, b, mx, my, margin)
        return cls(mx, my, dx, dy, x0, y0)

    @classmethod
    def from_bounds(cls, xmin, xmax, ymin, ymax, mx, my) -> "Grid":
        """Grid whose elements exactly cover ``[xmin, xmax] x [ymin, ymax]``."""
        mx, my = _checks.grid((mx, my))
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f"bounds must satisfy xmax > xmin and ymax > ymin, got "
                             f"x [{xmin}, {xmax}], y [{ymin}, {ymax}]")
        dx = (xmax - xmin) / mx
        dy = (ymax - ymin) / my
        return cls(mx, my, dx, dy, xmin + 0.5 * dx, ymin + 0.5 * dy)

    @property
    def x(self) -> np.ndarray:
        return self.x0 + self.dx * np.arange(self.mx)

    @property
    def y(self) -> np.ndarray:
        return self.y0 + self.dy * np.arange(self.my)

    @property
    def area(self) -> float:
        """Area of one element (m²)."""
        return self.dx * self.dy

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """Element centres ``(X, Y)``, each of shape (mx, my)."""
        return np.meshgrid(self.x, self.y, indexing="ij")

    @property
    def ratio(self) -> float:
        return self.dy / self.dx


@dataclass
class NormalResult:
    """Solution of the discrete normal problem: pressure ``pn`` (Pa) on the grid."""

    grid: Grid
    pn: np.ndarray
    fn: float
    approach: float
    iterations: int
    residual: float
    converged: bool
    #: loaded elements on the edge of the grid (a warning is issued when > 0)
    boundary_elements: int = 0

    @property
    def contact(self) -> np.ndarray:
        return self.pn > 0.0


@dataclass
class TangentialResult:
    """Solution of the steady-rolling tangential problem (rail on wheel, contact frame, SI).

    ``px, py`` (Pa), totals ``fx, fy`` (N), ``mz`` (N·m about the grid origin), ``adhesion``
    (True where the element sticks; False outside contact), ``iterations`` and the relative
    fixed-point ``residual`` (see :func:`wheelrail.exact._tangential_kernels.tang_residual`).
    """

    grid: Grid
    pn: np.ndarray
    px: np.ndarray
    py: np.ndarray
    fx: float
    fy: float
    mz: float
    adhesion: np.ndarray
    iterations: int
    residual: float
    converged: bool
    mu: float
    extra: dict = field(default_factory=dict)

    @property
    def contact(self) -> np.ndarray:
        return self.pn > 0.0

    @property
    def slip_fraction(self) -> float:
        c = self.contact
        n = int(c.sum())
        return float((c & ~self.adhesion).sum()) / n if n else 0.0


def _check_on_fail(on_fail):
    if on_fail not in ("raise", "return"):
        raise ValueError(f"on_fail must be 'raise' or 'return', got {on_fail!r}")


class ExactSolver:
    """Exact-theory solver for two bodies of one material (``E``, ``nu``).

    Influence-coefficient tables and their FFTs are built once per grid shape ``(mx, my)`` and
    element aspect ratio ``dy/dx`` and kept (the slip coefficients are dimensionless, the normal
    ones scale with ``dx``, both with ``1/G``), so repeated calls on a grid of unchanged shape
    never rebuild them.
    """

    def __init__(self, E: float = E_STEEL, nu: float = NU_STEEL, max_cached: int = 32):
        self.E = _checks.positive("E", E, "Pa")
        self.nu = _checks.in_range("nu", nu, 0.0, 0.5, hi_open=True)
        self.G = self.E / (2.0 * (1.0 + self.nu))
        self._cache: dict = {}
        self._max_cached = max_cached

    # -- influence coefficients -------------------------------------------------------------
    def kernels(self, grid: Grid):
        """(Bnear, An_hat, Bxx_hat, Bxy_hat, Byy_hat) for ``grid`` (dimensionless, G = dx = 1)."""
        if grid.mx * grid.my > MAX_ELEMENTS:
            raise ValueError(f"grid {grid.mx} x {grid.my}: mx * my must be <= {MAX_ELEMENTS} "
                             "(the solver keeps ~2 kB per element: tables, spectra, Anderson "
                             "pairs)")
        key = (grid.mx, grid.my, float(f"{grid.ratio:.12g}"))
        k = self._cache.get(key)
        if k is None:
            if len(self._cache) >= self._max_cached:
                self._cache.pop(next(iter(self._cache)))
            k = kernel_tables(grid.mx, grid.my, key[2], self.nu)
            self._cache[key] = k
        return k

    # -- normal problem ---------------------------------------------------------------------
    def solve_normal(self, grid: Grid, gap, *, fn=None, approach=None, tol=1e-8, maxit=1000,
                     init=None, on_fail="raise") -> NormalResult:
        """Discrete NORM: pressure ``pn >= 0`` with deformed gap ``gap + u_n - approach >= 0``,
        zero where loaded (Kalker 1990, sec. 5; Polonsky & Keer's CG, Wear 231, 1999).

        ``gap`` (m, shape (mx, my)) is the undeformed distance at the element centres, any
        (also non-Hertzian) shape. Give exactly one of ``fn`` (N) or ``approach`` (m).
        ``init`` (Pa, shape (mx, my)) starts the iteration (warm start). ``tol``: relative
        change of the pressure in the last step (Polonsky & Keer's criterion); the default 1e-8
        leaves pressure errors of ~3e-8 of p_max on 40 x 40 (against 1e-13).
        """
        _check_on_fail(on_fail)
        tol = _checks.positive("tol", tol)
        maxit = _checks.integer("maxit", maxit, 1, 10**6)
        h = _checks.finite_array("gap", gap)
        if h.shape != (grid.mx, grid.my):
            raise ValueError(f"gap must have shape {(grid.mx, grid.my)}, got {h.shape}")
        if (fn is None) == (approach is None):
            raise ValueError("give exactly one of fn (N) or approach (m)")
        p = np.zeros_like(h) if init is None else np.array(init, dtype=float, copy=True)
        if p.shape != h.shape:
            raise ValueError(f"init must have shape {h.shape}, got {p.shape}")
        p[p < 0] = 0.0
        _, An_hat, *_ = self.kernels(grid)
        cn = grid.dx / self.G
        if fn is not None:
            fn = _checks.nonnegative("fn", fn, "N")
            if fn == 0.0:
                return NormalResult(grid, np.zeros_like(h), 0.0, float(h.min()), 0, 0.0, True)
            delta, it, err = norm_solve(h, An_hat, cn, grid.area, fn, 0, p, tol, maxit)
        else:
            approach = _checks.finite("approach", approach)
            if approach <= h.min():
                return NormalResult(grid, np.zeros_like(h), 0.0, approach, 0, 0.0, True)
            if init is None:
                p[h < approach] = 1.0
            delta, it, err = norm_solve(h, An_hat, cn, grid.area, approach, 1, p, tol, maxit)
        conv = bool(err <= tol)
        res = NormalResult(grid, p, float(p.sum() * grid.area), float(delta), int(it),
                           float(err), conv)
        if not conv and on_fail == "raise":
            raise ConvergenceError(f"NORM did not converge: relative change {err:.3g} > tol "
                                   f"{tol:.3g} after {it} iterations", res)
        nb = int((p[0, :] > 0).sum() + (p[-1, :] > 0).sum() + (p[1:-1, 0] > 0).sum()
                 + (p[1:-1, -1] > 0).sum())
        res.boundary_elements = nb
        if nb:
            warnings.warn(f"NORM: {nb} loaded elements on the edge of the potential contact area; "
                          "the contact may extend beyond it: enlarge the grid", RuntimeWarning,
                          stacklevel=2)
        return res

    # -- tangential problem -----------------------------------------------------------------
    def solve_tangential(self, grid: Grid, pn, xi, eta, phi, *, mu, wx=None, wy=None,
                         tol=1e-6, maxit=500, init=None, alpha=3.0, memory=20,
                         spin_shift=SPIN_SHIFT, ftol=0.0, on_fail="raise") -> TangentialResult:
        """Steady-rolling TANG for the pressure ``pn`` (Pa, shape (mx, my), any distribution).

        Rigid slip ``w = (xi - phi y, eta + phi (x + spin_shift dx))`` (+ optional extra
        ``wx, wy`` arrays): the spin part is evaluated ``spin_shift`` elements upstream of the
        element centre, as CONTACT does with its parameter ``facphi`` (default 1/6; its
        user guide, kinematic input ``CHI, DQ, VELOC, FACPHI``), which makes coarse grids
        markedly more accurate under spin (docs/validation/exact.md);
        ``mu = inf`` drops the friction bound (pure adhesion: Kalker's linear theory on the
        grid). ``init`` = a previous :class:`TangentialResult` or a pair ``(px, py)``: warm
        start; a result also hands over its workspace (shared, not copied): the Anderson secant
        history, which stays valid while only creepages change, and its last two solves, from
        which a ramp of creepages is extrapolated (see
        :func:`wheelrail.exact._tangential_kernels.tang_steady_ws`). The default ``tol = 1e-6`` (max
        traction step relative to the largest traction max |p|, so that the accuracy is relative
        also where the tractions lie far below the bound mu pn: large mu, tiny creepages) left
        force errors below 3e-7 mu fn on 20 x 20 and 40 x 40 in the 21-case study of
        bench/bench_exact.py (cold, warm and ramp, against tol = 1e-10), far below the
        discretisation error. Stops when the relative fixed-point
        residual is <= ``tol`` or, with ``ftol > 0``, when the force-weighted step
        ``sum |f_I| / sum mu pn_I`` (bound on the force change of the last step in units of
        mu fn) is <= ``ftol``: a cheaper test for a given force accuracy (in that study
        ``ftol = 3e-6`` left errors up to 1e-6 mu fn, ``ftol = 1e-5`` up to 3.4e-6 mu fn (a step
        bound, not an error bound) with half the warm-start iterations of the default,
        ``ftol = 1e-4`` up to 2.6e-5 mu fn with a third of them; a solve stopped by this test
        returns the Anderson iterate of its last step where that lies within the step's size of
        the marched tractions; default off; ``residual`` stays the max-norm step). Raises :class:`ConvergenceError` otherwise (``on_fail="return"``
        returns with ``converged=False`` instead).
        """
        _check_on_fail(on_fail)
        pn = _checks.finite_array("pn", pn)
        if pn.shape != (grid.mx, grid.my):
            raise ValueError(f"pn must have shape {(grid.mx, grid.my)}, got {pn.shape}")
        if np.any(pn < 0):
            raise ValueError(f"pn must be >= 0 Pa everywhere, found {pn.min()!r}")
        xi = _checks.finite("xi", xi)
        eta = _checks.finite("eta", eta)
        phi = _checks.finite("phi", phi)
        mu = float(mu)
        if not (mu >= 0.0):
            raise ValueError(f"mu must be >= 0 (or inf for no bound), got {mu!r}")
        tol = _checks.positive("tol", tol)
        ftol = _checks.nonnegative("ftol", ftol)
        alpha = _checks.in_range("alpha", alpha, 0.5, 1e3)
        memory = _checks.integer("memory", memory, 0, 200)
        maxit = _checks.integer("maxit", maxit, 1, 10**6)
        X, Y = grid.mesh()
        Wx = xi - phi * Y
        spin_shift = _checks.in_range("spin_shift", spin_shift, -1.0, 1.0)
        Wy = eta + phi * (X + spin_shift * grid.dx)
        if wx is not None:
            Wx = Wx + _checks.finite_array("wx", wx)
        if wy is not None:
            Wy = Wy + _checks.finite_array("wy", wy)
        bounded = bool(np.isfinite(mu))
        g = mu * pn if bounded else np.zeros_like(pn)
        inc = pn > 0.0
        if init is None:
            px = np.zeros_like(pn)
            py = np.zeros_like(pn)
        else:
            if isinstance(init, TangentialResult):
                px, py = init.px, init.py
            else:
                px, py = init
            px = np.array(px, dtype=float, copy=True)
            py = np.array(py, dtype=float, copy=True)
            if px.shape != pn.shape or py.shape != pn.shape:
                raise ValueError(f"init tractions must have shape {pn.shape}")
        Bnear, _, Bxx, Bxy, Byy = self.kernels(grid)
        memory = int(memory)
        ws = None
        if isinstance(init, TangentialResult):
            ws = init.extra.get("workspace")
            if ws is not None and (ws[0].shape != (max(memory, 1), 2 * pn.size)):
                ws = None
        if ws is None:
            ws = new_workspace(grid.mx, grid.my, memory, False)
        it, rel, conv, adh = tang_steady_ws(np.ascontiguousarray(Wx),
                                               np.ascontiguousarray(Wy), g, inc, bounded, px, py,
                                               Bnear, Bxx, Bxy, Byy, 1.0 / self.G, alpha, memory,
                                               tol, int(maxit), *ws, ftol)
        dA = grid.area
        res = TangentialResult(grid=grid, pn=pn, px=px, py=py, fx=float(px.sum() * dA),
                               fy=float(py.sum() * dA),
                               mz=float(((X * py - Y * px).sum()) * dA), adhesion=adh,
                               iterations=int(it), residual=float(rel), converged=bool(conv),
                               mu=mu, extra={"workspace": ws})
        if not conv and on_fail == "raise":
            raise ConvergenceError(f"TANG did not converge: residual {rel:.3g} > tol {tol:.3g} "
                                   f"after {it} iterations (xi={xi!r}, eta={eta!r}, "
                                   f"phi={phi!r}, mu={mu!r}, grid {grid.mx}x{grid.my})", res)
        return res

    # -- Hertzian contact -------------------------------------------------------------------
    def hertz_gap(self, grid: Grid, a: float, b: float, fn: float) -> np.ndarray:
        """Gap ``A x^2 + B y^2`` whose Hertz solution is the ellipse (a, b) under ``fn``."""
        A, B = hertz_curvatures(a, b, fn, self.G / (1.0 - self.nu))
        X, Y = grid.mesh()
        return A * X * X + B * Y * Y

    def solve_hertz(self, a, b, fn, xi, eta, phi, *, mu, grid=(40, 40), margin=None,
                    pressure="norm", init=None, extrapolate=False,
                    **options) -> TangentialResult:
        """Steady rolling of a Hertzian contact with semi-axes ``a, b`` under ``fn``.

        ``pressure="norm"`` solves the discrete normal problem on the grid for the gap of the
        Hertz ellipse (as CONTACT does); ``"hertz"`` prescribes Hertz's ellipsoidal pressure at
        the element centres. ``init``: a previous result for the same a, b, fn and grid (its
        pressure is reused -- the normal problem does not depend on creepage for equal
        materials -- and its tractions start TANG). ``margin``: the potential contact area
        is the ellipse's bounding box enlarged by this fraction; default
        :func:`default_margin` (0.1, more on coarse grids so that the outer row of elements
        lies outside the ellipse).

        ``extrapolate=True``: Richardson extrapolation from the grid ``(mx, my)`` and the grid
        ``(2 mx, 2 my)`` with the discretisation's observed first order,
        ``F = 2 F(2n) - F(n)`` for ``fx, fy, mz`` (:func:`richardson`); tractions, maps and
        iterations are those of the fine grid, the two grids' forces are in
        ``extra["forces_coarse"]`` and ``extra["forces_fine"]``, the coarse grid's result in
        ``extra["coarse"]`` (an ``init`` from an extrapolated result warm-starts both grids).
        Convergence study: docs/validation/exact.md, "Extrapolated solves".
        """
        if extrapolate:
            return self._solve_hertz_extrapolated(a, b, fn, xi, eta, phi, mu=mu, grid=grid,
                                                  margin=margin, pressure=pressure, init=init,
                                                  **options)
        a = _checks.positive("a", a, "m")
        b = _checks.positive("b", b, "m")
        fn = _checks.positive("fn", fn, "N")
        mx, my = _checks.grid(grid)
        if margin is None:
            margin = default_margin(mx, my)
        g = Grid.around_ellipse(a, b, mx, my, margin)
        key = (a, b, fn, g, pressure, self.E, self.nu)
        if isinstance(init, TangentialResult) and init.extra.get("normal_key") == key:
            pn = init.pn
            nres = init.extra.get("normal")
        elif pressure == "norm":
            # start NORM from Hertz's ellipsoidal pressure: close to the discrete solution
            try:
                start = _hertz_pressure(g, a, b, fn)
            except ValueError:         # no element centre inside the ellipse: NORM's own start
                start = None
            nres = self.solve_normal(g, self.hertz_gap(g, a, b, fn), fn=fn, init=start)
            pn = nres.pn
            init = init if isinstance(init, TangentialResult) and init.px.shape == pn.shape else None
        elif pressure == "hertz":
            pn = _hertz_pressure(g, a, b, fn)
            nres = None
            init = init if isinstance(init, TangentialResult) and init.px.shape == pn.shape else None
        else:
            raise ValueError(f"pressure must be 'norm' or 'hertz', got {pressure!r}")
        res = self.solve_tangential(g, pn, xi, eta, phi, mu=mu, init=init, **options)
        res.extra["normal_key"] = key
        res.extra["normal"] = nres
        return res


    def _solve_hertz_extrapolated(self, a, b, fn, xi, eta, phi, *, mu, grid, margin, pressure,
                                  init, **options) -> TangentialResult:
        mx, my = _checks.grid(grid)
        fine_grid = _checks.grid((2 * mx, 2 * my))
        if margin is None:
            # one potential contact area for both grids (default_margin of the coarse grid)
            margin = default_margin(mx, my)
        init_c = init_f = None
        if isinstance(init, TangentialResult):
            init_f = init
            init_c = init.extra.get("coarse")
        kw = dict(mu=mu, margin=margin, pressure=pressure, **options)
        rc = self.solve_hertz(a, b, fn, xi, eta, phi, grid=(mx, my), init=init_c, **kw)
        rf = self.solve_hertz(a, b, fn, xi, eta, phi, grid=fine_grid, init=init_f, **kw)
        fc, ff = (rc.fx, rc.fy, rc.mz), (rf.fx, rf.fy, rf.mz)
        rf.fx, rf.fy, rf.mz = richardson(fc, ff)
        rf.converged = bool(rc.converged and rf.converged)
        rf.extra.update(coarse=rc, forces_coarse=fc, forces_fine=ff, extrapolated=True)
        return rf


def richardson(coarse, fine, order: float = 1.0):
    """Richardson extrapolation of values on grids of ``n`` and ``2 n`` elements per axis:
    ``fine + (fine - coarse) / (2**order - 1)``; ``order = 1`` (the exact solver's observed
    order, docs/validation/exact.md) gives ``2 fine - coarse``."""
    k = 1.0 / (2.0 ** order - 1.0)
    return tuple(float(f + k * (f - c)) for c, f in zip(coarse, fine))


def _hertz_pressure(grid: Grid, a: float, b: float, fn: float) -> np.ndarray:
    """Hertz's pressure shape sqrt(1 - (x/a)^2 - (y/b)^2) at the element centres (eq. 2),
    scaled so that the grid carries ``fn`` (sampled at the centres it carries p0 = 1.5 fn /
    (pi a b) only in the limit of fine grids: +0.6 % on 10 x 13). Raises ValueError when no
    element centre lies inside the ellipse (a grid too coarse for it)."""
    X, Y = grid.mesh()
    shape = np.sqrt(np.clip(1.0 - (X / a) ** 2 - (Y / b) ** 2, 0.0, None))
    s = shape.sum() * grid.area
    if not s > 0.0:
        raise ValueError(f"grid {grid.mx} x {grid.my} (element {grid.dx:.3g} x {grid.dy:.3g} m): no "
                         f"element centre lies inside the ellipse a = {a!r} m, b = {b!r} m; use "
                         "a finer grid or a smaller margin")
    return shape * (fn / s)


#: largest number of grid elements of one solve (512 x 512; the validation studies use up to
#: 1200 x 120)
MAX_ELEMENTS = 512 * 512


def default_margin(mx: int, my: int) -> float:
    """0.1, or 2/min(mx, my) on grids coarser than 20: keeps the outer elements unloaded."""
    return max(0.1, 2.0 / min(mx, my))


_DEFAULT: dict = {}


def default_solver(E: float = E_STEEL, nu: float = NU_STEEL) -> ExactSolver:
    """A shared :class:`ExactSolver` per material, so its influence-coefficient cache persists."""
    key = (float(E), float(nu))
    s = _DEFAULT.get(key)
    if s is None:
        s = _DEFAULT[key] = ExactSolver(E, nu)
    return s
