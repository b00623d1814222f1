"""Creep-force curves of every registered method for one wheel-rail contact.

A wheel of rolling radius 0.46 m with a straight tread on a rail head of radius 0.3 m under
50 kN (the nominal S1002/60E1 tread contact, order of magnitude), steel on steel, mu = 0.3.
Writes ``creep_curves.csv`` (one row per point and method) and ``creep_curves.png``.
"""
from __future__ import annotations

import csv
import math
import pathlib
import time

import numpy as np

import wheelrail
from wheelrail import hertz
from viz.contact_figures import creep_curves, patch_maps

FN = 5.0e4
MU = 0.3


def contact():
    return hertz.from_radii(0.46, math.inf, 0.3, FN)


def compute(methods=None, npts=41, grid=(20, 20)):
    h = contact()
    methods = methods or [m for m in wheelrail.methods()]
    s = np.linspace(0.0, 6e-3, npts)
    cases = {
        "xi": [(v, 0.0, 0.0) for v in s],
        "eta": [(0.0, v, 0.0) for v in s],
        "eta+spin": [(0.0, v, 1.0) for v in s],
    }
    out = {}
    timing = {}
    for m in methods:
        # warm-up: the first call compiles (numba JIT) or loads the method's kernels and builds
        # its caches; JIT warm-up stays out of the timings
        wheelrail.creep_forces(h.a, h.b, FN, *cases["eta+spin"][1], mu=MU, method=m, grid=grid)
        t0 = time.perf_counter()
        n = 0
        for name, cs in cases.items():
            out[(m, name)] = np.array([
                [(r := wheelrail.creep_forces(h.a, h.b, FN, *c, mu=MU, method=m, grid=grid)).fx,
                 r.fy, r.mz] for c in cs])
            n += len(cs)
        timing[m] = (time.perf_counter() - t0) / n * 1e6
    return h, s, out, timing


def main(out_dir="out", methods=None):
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    h, s, res, timing = compute(methods)
    methods = sorted({m for m, _ in res})
    with open(out_dir / "creep_curves.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "case", "xi", "eta", "phi_per_m", "fx_N", "fy_N", "mz_Nm"])
        for (m, case), arr in sorted(res.items()):
            for v, (fx, fy, mz) in zip(s, arr):
                xi, eta, phi = {"xi": (v, 0, 0), "eta": (0, v, 0), "eta+spin": (0, v, 1.0)}[case]
                w.writerow([m, case, xi, eta, phi, fx, fy, mz])
    lim = (-1.3, 0.05)
    panels = [
        dict(x=s * 1e3, xlabel="ξ (‰)", ylabel="Fx / (μ fn)", title="longitudinal creepage",
             curves={m: res[(m, "xi")][:, 0] / (MU * FN) for m in methods}, ylim=lim),
        dict(x=s * 1e3, xlabel="η (‰)", ylabel="Fy / (μ fn)", title="lateral creepage",
             curves={m: res[(m, "eta")][:, 1] / (MU * FN) for m in methods}, ylim=lim),
        dict(x=s * 1e3, xlabel="η (‰)", ylabel="Fy / (μ fn)", title="lateral creepage, φ = 1 1/m",
             curves={m: res[(m, "eta+spin")][:, 1] / (MU * FN) for m in methods}, ylim=lim),
    ]
    creep_curves(out_dir / "creep_curves.png", panels,
                 title=f"a = {h.a * 1e3:.2f} mm, b = {h.b * 1e3:.2f} mm, fn = {FN / 1e3:.0f} kN, μ = {MU}")
    maps = {m: wheelrail.creep_forces(h.a, h.b, FN, 1e-3, 1e-3, 0.2, mu=MU, method=m, grid=(24, 24))
            for m in methods if m != "linear"}
    patch_maps(out_dir / "patch_maps.png", maps, title="ξ = η = 1‰, φ = 0.2 1/m")
    print(f"contact demo: {len(methods)} methods -> {out_dir}/creep_curves.csv, creep_curves.png, patch_maps.png")
    for m in methods:
        print(f"  {m:18s} {timing[m]:9.1f} us/call (Python entry, incl. validation and maps; "
              "after one warm-up call)")
    return out_dir


if __name__ == "__main__":
    main()
