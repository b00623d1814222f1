"""Exact-theory solver (wheelrail.exact): time per contact at 20×20, 40×40, 80×80.

Timed through the nopython entry ``solve_hertz_nb`` (the time-stepping path: no Python
dispatch), influence-coefficient FFTs built once per grid beforehand (they are cached per grid
shape and element aspect ratio). *Cold*: tractions and pressure from zero, NORM + TANG.
*Warm*: pressure reused (the normal problem does not depend on creepage for equal materials)
and tractions started from the solution at 1 % smaller creepages and spin (one previous solve);
*ramp*: the third solve of the ramp 0.98, 0.99, 1 times the creepages through one workspace
(the solver extrapolates from the last two solutions). Medians over repetitions and three
cases: creepage only, creepage + spin, spin-dominated. Stopping tests compared at 40×40: time,
iterations and the worst force error of the three cases (cold, warm, ramp) against a solve to
1e-10, in units of mu fn (Mz over mu fn sqrt(ab)); their robustness over 21 cases
(:func:`stop_study`). The machine is shared: compare rows of one run, not runs.
"""
from __future__ import annotations

import time

import numpy as np

from wheelrail import kernels as K
from wheelrail.creep import E_STEEL as E
from wheelrail.creep import NU_STEEL as NU

G = E / (2 * (1 + NU))
A, B, FN, MU = 6e-3, 4e-3, 60e3, 0.3
CASES = ((1.0e-3, 0.0, 0.0), (1.0e-3, 1.0e-3, 1.0), (0.0, 5.0e-4, 5.0))
TOL, MAXIT, ALPHA, MEM, SHIFT = 1e-6, 1000, 3.0, 20, 1.0 / 6.0


def _solve(kern, pn, px, py, ws, solve_pn, c, tol=TOL, ftol=0.0):
    return K.solve_hertz_nb(A, B, FN, c[0], c[1], c[2], MU, G, NU, 0.1, *kern, pn, px, py, *ws,
                            solve_pn, tol, MAXIT, ALPHA, MEM, SHIFT, ftol)


def _ws(m):
    return K.new_workspace(m, m, MEM)


def _time_prepared(prepare, fun, reps):
    """Median time of fun(*prepare()) with the preparation (copies) outside the timing."""
    ts = []
    for _ in range(reps):
        args = prepare()
        t0 = time.perf_counter()
        out = fun(*args)
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), out


def _time(fun, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fun()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), out


def _err(out, ref):
    """Force error in units of mu fn (Mz: of mu fn sqrt(ab))."""
    return max(abs(out[0] - ref[0]), abs(out[1] - ref[1]),
               abs(out[2] - ref[2]) / np.sqrt(A * B)) / (MU * FN)


def measure(m, reps=7, tol=TOL, ftol=0.0):
    """(cold ms, warm ms, cold iterations, warm iterations, NORM-only ms, worst force error in
    mu fn against tol = 1e-10) medians over CASES (the error: maximum)."""
    kern = K.kernel_tables(m, m, (B * m) / (A * m), NU)
    cold, warm, itc, itw, tn, err, seq, its = [], [], [], [], [], [], [], []
    for c in CASES:
        c0 = tuple(0.99 * v for v in c)
        z = lambda: (np.zeros((m, m)), np.zeros((m, m)), np.zeros((m, m)))

        def prep_cold():
            return z() + (_ws(m),)

        def run_cold(pn, px, py, ws):
            return _solve(kern, pn, px, py, ws, True, c, tol, ftol)

        run_cold(*prep_cold())                     # JIT warm-up, not timed
        t, out = _time_prepared(prep_cold, run_cold, reps)
        assert out[5], "exact solver did not converge in the benchmark"
        cold.append(t)
        itc.append(out[3])
        pn, px0, py0 = z()
        ws0 = _ws(m)
        _solve(kern, pn, px0, py0, ws0, True, c0, tol, ftol)   # previous state: 1 % smaller

        def prep_warm():
            return px0.copy(), py0.copy(), tuple(w.copy() for w in ws0)

        def run_warm(px, py, ws):
            return _solve(kern, pn, px, py, ws, False, c, tol, ftol)

        outc = out
        t, out = _time_prepared(prep_warm, run_warm, reps)
        assert out[5]
        warm.append(t)
        itw.append(out[3])
        outw = out
        pn1, pxs, pys = z()
        wss = _ws(m)
        _solve(kern, pn1, pxs, pys, wss, True, tuple(0.98 * v for v in c), tol, ftol)
        _solve(kern, pn1, pxs, pys, wss, False, c0, tol, ftol)

        def prep_seq():
            return pxs.copy(), pys.copy(), tuple(w.copy() for w in wss)

        t, out = _time_prepared(prep_seq, run_warm, reps)
        assert out[5]
        seq.append(t)
        its.append(out[3])
        ref = _solve(kern, *z(), _ws(m), True, c, 1e-10)
        err.append(max(_err(outc, ref), _err(outw, ref), _err(out, ref)))
        h = np.empty((m, m))
        dx, dy, x0, y0 = K.hertz_grid(A, B, m, m, 0.1)
        Ah, Bh = K.hertz_curvatures(A, B, FN, G / (1 - NU))
        X, Y = np.meshgrid(x0 + dx * np.arange(m), y0 + dy * np.arange(m), indexing="ij")
        h[:] = Ah * X ** 2 + Bh * Y ** 2

        def run_norm():
            p = np.zeros((m, m))
            return K.norm_solve(h, kern[1], dx / G, dx * dy, FN, 0, p, 1e-8, 1000)

        run_norm()
        t, _ = _time(run_norm, reps)
        tn.append(t)
    return (1e3 * np.median(cold), 1e3 * np.median(warm), int(np.median(itc)),
            int(np.median(itw)), 1e3 * np.median(tn), max(err), 1e3 * np.median(seq),
            int(np.median(its)))


#: the robustness study of the stopping tests: three ellipses x seven creepage sets (xi, eta, phi)
STUDY_AB = ((6e-3, 4e-3), (8e-3, 2e-3), (3e-3, 9e-3))
STUDY_CREEP = ((1e-3, 0.0, 0.0), (1e-3, 1e-3, 1.0), (0.0, 5e-4, 5.0), (1e-4, 0.0, 0.0),
               (3e-3, -1e-3, 0.5), (0.0, 2e-4, 0.0), (0.0, 0.0, 8.0))


def stop_study(m, stops):
    """Worst force error (mu fn; Mz over mu fn sqrt(ab)) and mean iterations per stopping test
    over STUDY_AB x STUDY_CREEP, cold, warm (one previous solve at 0.99 times the creepages)
    and ramp (after 0.98 and 0.99), against a cold solve to 1e-10."""
    out = {s: [0.0, [], [], []] for s in stops}
    for a, b in STUDY_AB:
        kern = K.kernel_tables(m, m, b / a, NU)

        def solve(c, pn, px, py, ws, spn, tol, ftol):
            return K.solve_hertz_nb(a, b, FN, c[0], c[1], c[2], MU, G, NU, 0.1, *kern, pn, px,
                                    py, *ws, spn, tol, 5000, ALPHA, MEM, SHIFT, ftol)

        for c in STUDY_CREEP:
            z = lambda: (np.zeros((m, m)), np.zeros((m, m)), np.zeros((m, m)), _ws(m))
            ref = solve(c, *z(), True, 1e-10, 0.0)
            sc = np.sqrt(a * b)
            for s in stops:
                tol, ftol = s
                e = lambda r: max(abs(r[0] - ref[0]), abs(r[1] - ref[1]),
                                  abs(r[2] - ref[2]) / sc) / (MU * FN)
                pn, px, py, ws = z()
                r = solve(c, pn, px, py, ws, True, tol, ftol)          # cold
                worst = e(r)
                out[s][1].append(r[3])
                pn, px, py, ws = z()
                solve(tuple(0.99 * v for v in c), pn, px, py, ws, True, tol, ftol)
                r = solve(c, pn, px, py, ws, False, tol, ftol)         # warm
                worst = max(worst, e(r))
                out[s][2].append(r[3])
                pn, px, py, ws = z()
                solve(tuple(0.98 * v for v in c), pn, px, py, ws, True, tol, ftol)
                solve(tuple(0.99 * v for v in c), pn, px, py, ws, False, tol, ftol)
                r = solve(c, pn, px, py, ws, False, tol, ftol)         # ramp
                worst = max(worst, e(r))
                out[s][3].append(r[3])
                out[s][0] = max(out[s][0], worst)
    return {s: (v[0], np.mean(v[1]), np.mean(v[2]), np.mean(v[3])) for s, v in out.items()}


def run() -> str:
    rows = []
    for m in (20, 40, 80):
        rows.append((m,) + measure(m, reps=7 if m < 80 else 3))
    N = np.array([r[0] ** 2 for r in rows], float)
    kc = np.polyfit(np.log(N), np.log([r[1] for r in rows]), 1)[0]
    kw = np.polyfit(np.log(N), np.log([r[2] for r in rows]), 1)[0]
    per_ev = [r[2] / (r[4] + 1) for r in rows]
    ki = np.polyfit(np.log(N), np.log(per_ev), 1)[0]
    kit = np.polyfit(np.log(N), np.log([max(r[3], 1) for r in rows]), 1)[0]
    stops = [("max step ≤ 1e-8", 1e-8, 0.0), ("max step ≤ 1e-6 (default)", 1e-6, 0.0),
             ("max step ≤ 1e-5", 1e-5, 0.0), ("force step ≤ 3e-6", 1e-6, 3e-6),
             ("force step ≤ 1e-5", 1e-6, 1e-5), ("force step ≤ 3e-5", 1e-6, 3e-5),
             ("force step ≤ 1e-4", 1e-6, 1e-4)]
    srows = [(name,) + measure(40, reps=7, tol=t, ftol=f) for name, t, f in stops]
    study = {m: stop_study(m, [(t, f) for _, t, f in stops]) for m in (20, 40)}
    out = ["## Exact theory (Kalker's variational theory, `method=\"exact\"`)\n",
           "Through the nopython entry `wheelrail.kernels.solve_hertz_nb`, one core; a = 6 mm,",
           "b = 4 mm, fn = 60 kN, μ = 0.3; median over three cases (ξ = 1 ‰; ξ = η = 1 ‰ with",
           "φ = 1 1/m; η = 0.5 ‰ with φ = 5 1/m). Tolerance 1e-6 on the relative fixed-point step",
           "(the solver's default).",
           "Cold = NORM + TANG from zero; warm = pressure reused, tractions and Anderson history from",
           "the solution at 1 % smaller creepages. Aims: 40×40 under 5 ms cold and 0.5 ms warm",
           "(the warm aim not met at the default stopping test; reached only with the opt-in force-step",
           "test at 1e-4, whose time and worst force error are in the two tables below; why we judge it",
           "out of reach at the default: docs/validation/exact.md, Speed, \"Why 0.5 ms warm is out of reach\";",
           "CONTACT's SteadyGS on the same problem, measured on this machine: 77 / 46.7 ms).",
           "Ramp = the third solve of 0.98, 0.99, 1 times the creepages through one workspace (the",
           "solver extrapolates from the last two solutions).",
           "Force error: worst of the three cases, cold, warm and ramp, against a solve to 1e-10, in",
           "μ·fn (Mz in μ·fn·√(ab)).\n",
           "| grid | cold ms | warm ms | ramp ms | TANG iterations cold / warm / ramp | NORM alone ms | "
           "ms per TANG evaluation (warm) | force error |",
           "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for (m, c, w, ic, iw, tn, e, sq, isq), pe in zip(rows, per_ev):
        out.append(f"| {m}×{m} | {c:.2f} | {w:.2f} | {sq:.2f} | {ic} / {iw} / {isq} | {tn:.2f} | "
                   f"{pe:.3f} | {e:.1e} |")
    out += ["",
            f"Measured scaling with the number of elements N: cold time ∝ N^{kc:.2f}, warm time ∝ "
            f"N^{kw:.2f}; the cost of one slip evaluation + march ∝ N^{ki:.2f} (FFT products, "
            f"O(N log N)) and the iteration count ∝ N^{kit:.2f}.", "",
            "Stopping tests at 40×40 (*max step*: max_I |march(p)_I - p_I| / max_I |march(p)_I|, the default "
            "test; *force step*: Σ_I |march(p)_I - p_I| / Σ_I μ pn_I, the bound on the force change "
            "of the step in μ·fn, option `ftol`, stopping at whichever test passes first):\n",
            "| stopping test | cold ms | warm ms | ramp ms | iterations cold / warm / ramp | "
            "force error |",
            "|---|---:|---:|---:|---:|---:|"]
    for name, c, w, ic, iw, tn, e, sq, isq in srows:
        out.append(f"| {name} | {c:.2f} | {w:.2f} | {sq:.2f} | {ic} / {iw} / {isq} | {e:.1e} |")
    out += ["", f"Robustness of the stopping tests: {len(STUDY_AB) * len(STUDY_CREEP)} cases "
            "(a × b = 6 × 4, 8 × 2, 3 × 9 mm; (ξ, η, φ) = (1‰, 0, 0), (1‰, 1‰, 1/m), (0, 0.5‰, "
            "5/m), (0.1‰, 0, 0), (3‰, -1‰, 0.5/m), (0, 0.2‰, 0), (0, 0, 8/m)), each cold, warm "
            "and ramp; worst force error in μ·fn against 1e-10 and mean iterations:\n",
            "| stopping test | 20×20 worst error | 20×20 iterations cold / warm / ramp | "
            "40×40 worst error | 40×40 iterations cold / warm / ramp |",
            "|---|---:|---:|---:|---:|"]
    for name, t, f in stops:
        cells = []
        for m in (20, 40):
            e, ic, iw, ir = study[m][(t, f)]
            cells += [f"{e:.1e}", f"{ic:.1f} / {iw:.1f} / {ir:.1f}"]
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    print(run())
