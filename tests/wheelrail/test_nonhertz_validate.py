"""Long validation of wheelrail.nonhertz (``make validate``): grid convergence of the exact
solver on the non-elliptic S1002/60E1 gaps (the reference of docs/validation/nonhertz.md)
and the comparison table of the fast methods against it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wheelrail.nonhertz import compare as C
from wheelrail.nonhertz import patch_forces
from tests.conftest import SHARED

pytestmark = pytest.mark.validate


@pytest.fixture(scope="module")
def cases():
    # 4 S1002 cases, plus 3 on the measured wheels of ../shared/profiles when it is there
    # (standard_cases leaves a missing file out silently: the count makes that visible)
    out = C.standard_cases(SHARED if SHARED.is_dir() else None)
    assert len(out) == (7 if SHARED.is_dir() else 4), [c.name for c in out]
    return out


def test_exact_gap_grid_convergence(cases):
    """Convergence study (the reference's accuracy): at 100x100 and 140x140 the area, pmax and
    creep forces agree to 1.5 %, 3 % and 1.5 % of mu fn; the differences shrink from
    50x50 -> 100x100 to 100x100 -> 140x140 (first-order convergence of the piecewise-constant
    tractions, Kalker 1990 ch. 5)."""
    for c in cases:
        rs = [patch_forces(c.gap, c.xi, c.eta, c.phi, mu=c.mu, fn=c.fn, method="exact-gap",
                           grid=(n, n)) for n in (50, 100, 140)]
        s = c.mu * c.fn
        dF = [math.hypot(a.fx - b.fx, a.fy - b.fy) / s for a, b in zip(rs[:-1], rs[1:])]
        dA = [abs(a.extra["area"] / b.extra["area"] - 1) for a, b in zip(rs[:-1], rs[1:])]
        assert dF[1] < 0.015, (c.name, dF)
        assert dA[1] < 0.015, (c.name, dA)
        assert abs(rs[1].extra["pmax"] / rs[2].extra["pmax"] - 1) < 0.03, c.name
        assert dF[1] <= dF[0] + 2e-3, (c.name, dF)


def test_fast_methods_against_exact_on_non_elliptic_patches(cases):
    """Figures of docs/validation/nonhertz.md. Asserted: Coulomb (|F| <= mu fn) and the
    ranking the construction implies on elliptic-like patches — the two methods with a Hertz
    correction (equivalent-elastic, STRIPES) have a smaller mean area error than
    Kik-Piotrowski, whose factor 0.55 over-sizes the patch (analytic: +6.6 % on a circle,
    test_nonhertz.py)."""
    res = [C.compare_case(c) for c in cases]
    print()
    print(C.markdown_table(res))
    for r in res:
        for m, row in r["methods"].items():
            f = row["result"]
            assert math.hypot(f.fx, f.fy) <= r["case"].mu * r["case"].fn * (1 + 1e-9)
    mean = {m: np.mean([abs(r["methods"][m]["area"]) for r in res]) for m in C.METHODS}
    assert mean["equivalent-elastic"] < mean["kik-piotrowski"]
    assert mean["stripes"] < mean["kik-piotrowski"]
