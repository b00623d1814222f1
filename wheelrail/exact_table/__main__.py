"""``python -m wheelrail.exact_table build --nu NU --out FILE [grid options] [--scheduler ADDR]``:
build a table of the exact theory (:func:`wheelrail.exact_table.build.build`), progress on
stdout; ``info FILE`` prints a table's grid and build record."""
from __future__ import annotations

import argparse

from .build import DEFAULT_GRID, build, save


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m wheelrail.exact_table")
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build a table from extrapolated exact solves")
    b.add_argument("--nu", type=float, required=True, help="Poisson's ratio of both bodies")
    b.add_argument("--out", required=True, help="output file (.npz)")
    g = DEFAULT_GRID
    b.add_argument("--nab", type=int, default=g["nab"], help="a/b nodes (log-uniform)")
    b.add_argument("--ab-range", type=float, nargs=2, default=g["ab_range"],
                   metavar=("LO", "HI"), help="a/b range")
    b.add_argument("--nt", type=int, default=g["nt"], help="nodes in t = r/(1+r), ends included")
    b.add_argument("--nth", type=int, default=g["nth"], help="theta nodes in [0, pi/2]")
    b.add_argument("--nbe", type=int, default=g["nbe"],
                   help="uniform beta nodes in [-pi/2, pi/2] (odd)")
    b.add_argument("--pole-split", type=int, default=g["pole_split"],
                   help="beta nodes added in the step next to each pole")
    b.add_argument("--mesh", type=int, default=g["mesh"],
                   help="coarse grid n of the n/2n extrapolated exact solves")
    b.add_argument("--fine-below", type=float, default=g["fine_below"],
                   help="a/b below which the nodes use --fine-mesh")
    b.add_argument("--fine-mesh", type=int, default=g["fine_mesh"],
                   help="coarse grid n of the solves of the nodes below --fine-below")
    b.add_argument("--scheduler", default=None,
                   help="address of a Dask scheduler (default: run in this process)")
    i = sub.add_parser("info", help="grid and build record of a table file")
    i.add_argument("file")
    a = ap.parse_args(argv)
    if a.cmd == "build":
        arrays = build(a.nu, nab=a.nab, ab_range=tuple(a.ab_range), nt=a.nt, nth=a.nth,
                       nbe=a.nbe, pole_split=a.pole_split, mesh=a.mesh,
                       fine_below=a.fine_below, fine_mesh=a.fine_mesh,
                       scheduler=a.scheduler, progress=print)
        save(a.out, arrays)
        print(f"wrote {a.out}: {int(arrays['solves'])} solves in {float(arrays['seconds']):.0f} s, "
              f"{int(arrays['missed'])} above tolerance")
    else:
        from . import ExactTable
        t = ExactTable.from_file(a.file)
        print(f"{a.file}: nu = {t.nu}, a/b {t.ab_range[0]:g}-{t.ab_range[1]:g}, nodes "
              f"(a/b, t, theta, beta) = {t.shape}, exact solves n/2n extrapolated, n per a/b "
              f"node {t.mesh.tolist()}; {t.info}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
