"""Static figures: which points one line joins (sweeps), how patch arrows are thinned."""
from __future__ import annotations

from viz import sweep_figures


def test_cone_and_profile_points_are_not_joined(tmp_path):
    # the conicity sweep's rows: the 0.05 scene is an exact cone, 0.18 and 0.4 profiles
    rows = [{"conicity": 0.05, "method": "fastsim", "wheel_rail": "cone", "critical_speed_kmh": 185.5},
            {"conicity": 0.4, "method": "fastsim", "wheel_rail": "profiles", "critical_speed_kmh": 70.4},
            {"conicity": 0.18, "method": "fastsim", "wheel_rail": "profiles", "critical_speed_kmh": 97.9}]
    g = sweep_figures.line_groups(rows, "conicity", "critical_speed_kmh")
    assert g == {("fastsim", "cone"): [(0.05, 185.5)],
                 ("fastsim", "profiles"): [(0.18, 97.9), (0.4, 70.4)]}
    assert sweep_figures.stability_map(tmp_path / "m.png", rows, x="conicity").exists()
    # rows without the keys (older sweep tables) still form one line
    old = [{k: v for k, v in r.items() if k != "wheel_rail"} for r in rows]
    assert list(sweep_figures.line_groups(old, "conicity", "critical_speed_kmh")) == [("fastsim", "")]


def test_patch_arrows_are_thinned_to_one_per_cell():
    # a 40 x 40 lattice of points: one arrow per cell of the 16 x 16 lattice, so 256, each in
    # its own cell (by construction of the thinning, counted here by hand)
    import numpy as np
    from viz.contact_figures import _one_per_cell
    x, y = np.meshgrid(np.linspace(-6, 6, 40), np.linspace(-4, 4, 40), indexing="ij")
    k = _one_per_cell(x, y)
    assert k.size == 256
    cells = {(min(int(16 * (x.ravel()[i] + 6) / 12), 15), min(int(16 * (y.ravel()[i] + 4) / 8), 15))
             for i in k}
    assert len(cells) == 256
    assert _one_per_cell(np.zeros(0), np.zeros(0)).size == 0
