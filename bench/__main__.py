"""Run every benchmark section and write BENCHMARKS.md.

Each module ``bench/bench_<name>.py`` exposes ``run() -> str`` returning a Markdown section.
Timings are medians after JIT warm-up, measured side by side in this one process; the machine
is noted at the top. ``python -m bench --only fastsim`` runs a subset and replaces only those
sections of an existing file.
"""
from __future__ import annotations

import argparse
import datetime
import importlib
import os
import pathlib
import platform
import time


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import numpy

    return (f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}, "
            f"numpy {numpy.__version__}, numba {numba.__version__}")


def main() -> None:
    ap = argparse.ArgumentParser(prog="python -m bench")
    ap.add_argument("--out", default="BENCHMARKS.md")
    ap.add_argument("--only", nargs="*", default=None, help="section names (bench_<name>.py)")
    args = ap.parse_args()
    here = pathlib.Path(__file__).parent
    names = sorted(p.stem[len("bench_"):] for p in here.glob("bench_*.py"))
    if args.only:
        names = [n for n in names if n in args.only]
    parts = [
        "# Benchmarks\n",
        f"Written by `make bench` on {datetime.date.today().isoformat()}.  ",
        f"Machine: {machine()}.  ",
        "All times are medians after JIT warm-up, single thread unless a row says otherwise; "
        "ratios are measured side by side in the same run.\n",
    ]
    out = pathlib.Path(args.out)
    kept = _sections(out.read_text()) if args.only and out.exists() else {}
    new = {}
    for n in names:
        t0 = time.perf_counter()
        mod = importlib.import_module(f"bench.bench_{n}")
        section = mod.run()
        new[n] = section.rstrip() + f"\n\n_(section `{n}` took {time.perf_counter() - t0:.1f} s)_\n"
        print(f"bench {n}: done in {time.perf_counter() - t0:.1f} s", flush=True)
    if kept:
        today = _rerun_today(out.read_text(), datetime.date.today().isoformat())
        rerun = sorted(set(new) | today)
        parts[1] = (f"Written by `make bench`; sections {', '.join(f'`{n}`' for n in rerun)} rerun on "
                    f"{datetime.date.today().isoformat()} with `python -m bench --only ...`, the others "
                    "as last written (each section's footer gives its run time).  ")
    every = sorted(set(kept) | set(new))
    parts += [new.get(n, kept.get(n)) for n in every]
    out.write_text("\n".join(parts))
    print(f"wrote {args.out}")


def _rerun_today(text: str, today: str) -> set:
    """The sections an earlier ``--only`` call of the same day reran (from the file's header)."""
    for line in text.splitlines()[:4]:
        if line.startswith("Written by `make bench`; sections ") and f" rerun on {today} " in line:
            head = line[len("Written by `make bench`; sections "):line.index(" rerun on ")]
            return {n.strip(" `") for n in head.split(",")}
    return set()


def _sections(text: str) -> dict:
    """The sections of a BENCHMARKS.md by module name: from a ``## `` heading to the footer
    ``_(section `name` took ...)_`` that closes it."""
    found, block = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            block = [line]
        elif block is not None:
            block.append(line)
            if line.startswith("_(section `"):
                name = line[len("_(section `"):].split("`", 1)[0]
                found[name] = "\n".join(block) + "\n"
                block = None
    return found


if __name__ == "__main__":
    main()
