"""Static figures of creep-force curves and contact patches (matplotlib; plain arrays in)."""
from __future__ import annotations


import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from viz._io import save_png  # noqa: E402
import numpy as np  # noqa: E402


def creep_curves(path, panels, *, title=""):
    """One subplot per panel. ``panels``: list of dicts with ``x`` (array), ``xlabel``,
    ``ylabel`` and ``curves`` = {label: y-array}. Writes a PNG to ``path``."""
    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.0), squeeze=False)
    for ax, p in zip(axes[0], panels):
        for label, y in p["curves"].items():
            style = "--" if label == "linear" else "-"
            ax.plot(p["x"], y, style, label=label, lw=1.6)
        ax.set_xlabel(p["xlabel"])
        ax.set_ylabel(p["ylabel"])
        ax.set_title(p.get("title", ""), fontsize=10)
        ax.grid(True, alpha=0.3)
        if "ylim" in p:
            ax.set_ylim(*p["ylim"])
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return save_png(fig, path)


def _one_per_cell(x, y, n=16):
    """Indices of one point per cell of an n x n lattice over the points' box (arrow
    thinning: a few hundred arrows drawn at element size are unreadable)."""
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    if x.size == 0:
        return np.zeros(0, dtype=int)
    def cell(v):
        lo, hi = v.min(), v.max()
        return np.minimum((n * (v - lo) / (hi - lo if hi > lo else 1.0)).astype(int), n - 1)
    _, first = np.unique(cell(x) * n + cell(y), return_index=True)
    return first


def patch_maps(path, results, *, title=""):
    """Side-by-side traction and adhesion maps of :class:`wheelrail.CreepResult` objects
    (``results`` = {label: result}): element centres, adhesion green, slip red; arrows of
    (px, py) thinned to one per cell of a 16 x 16 lattice, on one scale for all panels (the
    longest arrow of all is 0.9 cell)."""
    n = len(results)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.4), squeeze=False)
    parts = []
    pmax = 0.0
    for r in results.values():
        x, y = np.asarray(r.x).ravel() * 1e3, np.asarray(r.y).ravel() * 1e3
        loaded = (np.asarray(r.pn).ravel() > 0 if r.pn is not None
                  else np.ones_like(x, dtype=bool))
        px, py = np.asarray(r.px).ravel(), np.asarray(r.py).ravel()
        if loaded.any():
            pmax = max(pmax, float(np.nanmax(np.hypot(px[loaded], py[loaded]))))
        parts.append((x, y, loaded, px, py))
    for ax, (label, r), (x, y, loaded, px, py) in zip(axes[0], results.items(), parts):
        adh = np.asarray(r.adhesion).ravel() & loaded
        slip = ~np.asarray(r.adhesion).ravel() & loaded
        ax.scatter(y[adh], x[adh], s=8, c="tab:green", alpha=0.45, lw=0, label="adhesion")
        ax.scatter(y[slip], x[slip], s=8, c="tab:red", alpha=0.45, lw=0, label="slip")
        idx = np.nonzero(loaded)[0]
        if idx.size and pmax > 0.0:
            k = idx[_one_per_cell(x[idx], y[idx])]
            cell = (x[idx].max() - x[idx].min()) / 16 or 1.0
            ax.quiver(y[k], x[k], py[k], px[k], angles="xy", scale_units="xy",
                      scale=pmax / (0.9 * cell), color="k", width=0.005)
        ax.set_xlabel("y (mm), lateral")
        ax.set_ylabel("x (mm), rolling direction")
        ax.set_aspect("equal")
        ax.set_title(f"{label}: Fx={r.fx / 1e3:.2f} kN, Fy={r.fy / 1e3:.2f} kN", fontsize=9)
        ax.legend(fontsize=7, loc="lower right")
    if title:
        fig.suptitle(title + "  (arrows: traction, one scale)", fontsize=11)
    fig.tight_layout()
    return save_png(fig, path)
