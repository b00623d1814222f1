"""The tabulated exact theory (method ``exact-table``): cost per contact beside FASTSIM and
accuracy against extrapolated exact solves, per family, beside FASTSIM.

Cost: ``exact_table_totals`` and ``fastsim_totals_ws`` (20×20, parabolic bound, three
flexibilities) called from a numba loop over the 2000 hunting-like contacts of
bench/bench_fastsim.py; median of 15 rounds, the two timed in turn within each, one core.

Accuracy, two case sets, reference = the exact solver extrapolated from 20×20 and 40×40
(``extrapolate=True``, default tolerance), errors in μ·fn (Fx, Fy) and μ·fn·√(ab) (Mz):
- the 3220 Hertzian cases of CONTACT's test table (``../shared/contact-examples/
  test_table_mx11.ref_fx``; case definitions of CONTACT's src/test_table.f90, as
  tests/wheelrail/_contact_table.py): a/b 0.2-5, μ = 0.3, G = 82 GPa, ν = 0.28;
- a held-out set not used to build the table (:func:`held_out_cases`): a/b log-uniform in
  0.05-20, creepage direction uniform on the sphere of scaled creepages, compressed magnitude
  t = r/(1+r) uniform in 0.01-0.99, steel, μ = 0.3, fn = 60 kN, √(ab) = 6 mm.
Families: longitudinal (ξ only), lateral (η only), spin (φ ≠ 0, ξ = 0: pure spin and spin with
lateral creepage), combined (ξ ≠ 0 with η or φ); the zero-creepage cases are in none. Both case
sets against the 20/40 and the 40/80 extrapolations, and the held-out cases at a/b < 0.35, where
the 20/40 extrapolation is not converged, against the 80/160 one (:func:`elongated_check`).
"""
from __future__ import annotations

import math
import pathlib
import sys
import time

import numpy as np
from numba import njit

import wheelrail
from wheelrail import kalker
from wheelrail.creep import E_STEEL
from wheelrail.creep import NU_STEEL as NU
from wheelrail.exact import ExactSolver
from wheelrail.exact_table import load
from wheelrail.exact_table._kernels import exact_table_totals

from .bench_fastsim import _cases, _interleaved_us, _loop_fastsim

G = E_STEEL / (2 * (1 + NU))
FAMILIES = ("longitudinal", "lateral", "spin", "combined")
REPO = pathlib.Path(__file__).resolve().parents[1]


@njit   # not cached: a cached loop would keep the code of the kernels it was compiled with
def _loop_table(coef, ccoef, meta, a, b, fn, xi, eta, phi):
    s = 0.0
    for k in range(a.size):
        fx, fy, mz = exact_table_totals(coef, ccoef, meta, a[k], b[k], fn[k], xi[k], eta[k],
                                        phi[k], 0.3, G, NU)
        s += fx + fy + mz
    return s


def cost() -> tuple[float, float]:
    """(µs per contact of exact-table, of FASTSIM 20×20), measured side by side."""
    a, b, fn, xi, eta, phi = _cases()
    coef, ccoef, meta = load().arrays()
    t_tab, t_fs = _interleaved_us([(_loop_table, (coef, ccoef, meta, a, b, fn, xi, eta, phi)),
                                   (_loop_fastsim, (a, b, fn, xi, eta, phi, 20, 20, 0, 0))], a.size)
    return t_tab, t_fs


def family(xi, eta, phi) -> str | None:
    if phi == 0.0 and eta == 0.0:
        return "longitudinal" if xi != 0.0 else None
    if phi == 0.0 and xi == 0.0:
        return "lateral"
    if xi == 0.0:
        return "spin"
    return "combined"


def contact_table_cases():
    """The 3220 cases as (a, b, fn, xi, eta, phi, mu, E, nu, scale_mz) in the file's order."""
    sys.path.insert(0, str(REPO / "tests" / "wheelrail"))
    import _contact_table as T

    s = ExactSolver(E=2 * T.G * (1 + T.NU), nu=T.NU)
    out = []
    for ie in range(len(T.ELLIP)):
        for isp in range(len(T.SPIN)):
            for ia in range(len(T.ANGLE)):
                for im in range(len(T.MAGN)):
                    a, b, xi, eta, phi, cp = T.case(ie, isp, ia, im, s)
                    # exact zeros where CONTACT's definition has cos(pi/2), sin(0) (-> family)
                    xi = 0.0 if abs(T.ANGLE[ia]) == math.pi / 2 else xi
                    out.append((a, b, T.FN, xi, eta, phi, T.MU, s.E, T.NU))
    return out


def held_out_cases(n=400, seed=20261223):
    """Random cases not used to build the table (module doc)."""
    rng = np.random.default_rng(seed)
    tab = load()
    lo, hi = tab.ab_range
    out = []
    for _ in range(n):
        ab = math.exp(rng.uniform(math.log(lo), math.log(hi)))
        sab, fn, mu = 6e-3, 60e3, 0.3
        a, b = sab * math.sqrt(ab), sab / math.sqrt(ab)
        c11, c22, c23, _ = kalker.coefficients(ab, NU)
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        t = rng.uniform(0.01, 0.99)
        r = t / (1 - t)
        k = G * a * b / (3 * mu * fn)
        out.append((a, b, fn, r * d[0] / (c11 * k), r * d[1] / (c22 * k),
                    r * d[2] / (c23 * k * sab), mu, E_STEEL, NU))
    return out


def reference(cases, progress=None, mesh=20):
    """Extrapolated exact solves (``mesh`` and ``2 mesh`` elements across) of ``cases``;
    consecutive cases of one contact warm-start from each other."""
    out = []
    prev = None
    for k, (a, b, fn, xi, eta, phi, mu, E, nu) in enumerate(cases):
        s = wheelrail.exact.default_solver(E, nu)
        init = prev if prev is not None and prev[0] == (a, b, fn, mu, E, nu) else None
        r = s.solve_hertz(a, b, fn, xi, eta, phi, mu=mu, grid=(mesh, mesh), extrapolate=True,
                          init=None if init is None else init[1], maxit=5000)
        prev = ((a, b, fn, mu, E, nu), r)
        out.append((r.fx, r.fy, r.mz))
        if progress and (k + 1) % 500 == 0:
            progress(k + 1, len(cases))
    return np.array(out)


def method_forces(cases, method, **opts):
    out = []
    for a, b, fn, xi, eta, phi, mu, E, nu in cases:
        r = wheelrail.creep_forces(a, b, fn, xi, eta, phi, mu=mu, E=E, nu=nu, method=method,
                                   **opts)
        out.append((r.fx, r.fy, r.mz))
    return np.array(out)


def errors(cases, forces, ref):
    """Errors (n, 3) normalised by mu fn, mu fn, mu fn sqrt(ab)."""
    sc = np.array([(mu * fn, mu * fn, mu * fn * math.sqrt(a * b))
                   for a, b, fn, xi, eta, phi, mu, E, nu in cases])
    return np.abs(forces - ref) / sc


#: the aim per component (Fx, Fy in mu fn; Mz in mu fn sqrt(ab)): a case above any one misses
BOUNDS = np.array([0.01, 0.01, 0.02])


def by_family(cases, err):
    """family -> (cases, array (3 stats max / mean / p95, 3 components), cases above
    :data:`BOUNDS`), for each family and 'all'."""
    fam = np.array([family(c[3], c[4], c[5]) or "" for c in cases])
    out = {}
    for f in FAMILIES + ("all",):
        m = fam != "" if f == "all" else fam == f
        if m.any():
            e = err[m]
            out[f] = (int(m.sum()), np.stack([e.max(0), e.mean(0), np.percentile(e, 95, axis=0)]),
                      int(np.any(e > BOUNDS, axis=1).sum()))
    return out


def accuracy(progress=None, mesh=20):
    """{set name: {method: by_family}} for the contact table's and the held-out cases, against
    the extrapolation from ``mesh`` and ``2 mesh`` elements."""
    sets = {}
    p = REPO.parent / "shared" / "contact-examples" / "test_table_mx11.ref_fx"
    if p.exists():
        sets["CONTACT test table (3220)"] = contact_table_cases()
    sets["held-out (400)"] = held_out_cases()
    out = {}
    for name, cs in sets.items():
        ref = reference(cs, progress, mesh)
        out[name] = {m: by_family(cs, errors(cs, method_forces(cs, m, **o), ref))
                     for m, o in (("exact-table", {}), ("fastsim", {"grid": (20, 20)}))}
    return out


#: a/b below which the held-out cases are also checked against 80/160 extrapolations
AB_ELONGATED = 0.35


def elongated_check(progress=None):
    """The held-out cases at a/b < :data:`AB_ELONGATED`, where the 20/40 extrapolation is not yet
    converged: errors of exact-table and of the 20/40 and 40/80 extrapolations against the 80/160
    one, {name: (cases, stats (3, 3), misses)} as :func:`by_family`'s 'all'."""
    cs = [c for c in held_out_cases() if c[0] / c[1] < AB_ELONGATED]
    ref = reference(cs, progress, 80)
    out = {}
    for name, f in (("exact-table", method_forces(cs, "exact-table")),
                    ("exact 20/40", reference(cs, None, 20)),
                    ("exact 40/80", reference(cs, None, 40))):
        out[name] = by_family(cs, errors(cs, f, ref))["all"]
    return out


def accuracy_markdown(acc) -> list[str]:
    out = []
    for name, res in acc.items():
        out += [f"{name}:\n", "| family | cases | method | Fx max / mean / p95 | Fy max / mean / p95 "
                "| Mz max / mean / p95 | misses |", "|---|---:|---|---:|---:|---:|---:|"]
        for f in FAMILIES + ("all",):
            for m, fams in res.items():
                if f in fams:
                    n, st, miss = fams[f]
                    out.append(f"| {f} | {n} | {m} | " + " | ".join(
                        f"{st[0, k]:.4f} / {st[1, k]:.4f} / {st[2, k]:.4f}" for k in range(3))
                        + f" | {miss} |")
        out.append("")
    return out


def run() -> str:
    t_tab, t_fs = cost()
    out = ["## Tabulated exact theory (exact-table)\n",
           "Cost per contact, totals kernel from a numba loop over 2000 hunting-like contacts,",
           "one core (aim: ≤ 1 µs):\n",
           "| kernel | µs per contact | relative to FASTSIM 20×20 |", "|---|---:|---:|",
           f"| exact_table_totals | {t_tab:.3f} | {t_tab / t_fs:.2f} |",
           f"| fastsim_totals_ws 20×20 | {t_fs:.3f} | 1.00 |", "",
           "Accuracy against the exact solver extrapolated from two grids; errors in μ·fn (Fx, Fy)",
           "and μ·fn·√(ab) (Mz), max / mean / 95th percentile (bench/bench_exact_table.py module",
           "doc for the case sets and families); a case misses when |ΔFx| or |ΔFy| > 0.01 or",
           "|ΔMz| > 0.02:\n"]
    t0 = time.perf_counter()
    for mesh in (20, 40):
        out.append(f"**Reference: extrapolated from {mesh}×{mesh} and {2 * mesh}×{2 * mesh}**\n")
        out += accuracy_markdown(accuracy(mesh=mesh))
    out += [f"**Held-out cases at a/b < {AB_ELONGATED} against the extrapolation from 80×80 and "
            "160×160**\n", "| against 80/160 | cases | Fx max / mean / p95 | Fy max / mean / p95 | "
            "Mz max / mean / p95 | misses |", "|---|---:|---:|---:|---:|---:|"]
    for name, (n, st, miss) in elongated_check().items():
        out.append(f"| {name} | {n} | " + " | ".join(
            f"{st[0, k]:.4f} / {st[1, k]:.4f} / {st[2, k]:.4f}" for k in range(3)) + f" | {miss} |")
    out.append("")
    out.append(f"(accuracy study {time.perf_counter() - t0:.0f} s)")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(run())
