"""Creep-force choices of the simulation whose kernels the callback takes from the library:
methods "exact-table", "fastsim-modified", "polach", "fastrip" and FASTSIM's second-order slip
march ([run] march).

The callback evaluates the tabulated exact theory (wheelrail.exact_table) from its userdata
block, the others' nopython kernels directly, and FASTSIM with the march the scenario names; at
every logged contact of a short run its (fx, fy, mz) equal ``wheelrail.creep_forces`` with the
same method and options at the logged inputs.
"""
from __future__ import annotations

import pathlib

import numpy as np

import wheelrail
import pytest

from sim import runner, scenario

SC = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios"


PARAMS = [
    ("exact-table", "projection", {}),
    ("fastsim", "second-order", {"march": "second-order"}),
    ("fastsim", "projection", {}),
    ("fastsim-modified", "projection", {}),
    ("polach", "projection", {}),
    ("fastrip", "projection", {}),
    ("fastsim-elliptic", "projection", {}),
    ("linear", "projection", {})]


@pytest.mark.parametrize("method, march, options", PARAMS)
def test_callback_forces_are_the_librarys(method, march, options):
    scn = scenario.load(SC / "study_0.40.toml").replace(method=method, march=march, grid=(16, 24),
                                                        duration_s=0.5).validate()
    s, ser = runner.run(scn, None, record=False)
    assert s["status"] == "ok", s["status_reason"]
    loaded = np.nan_to_num(ser["fn"]) > 0
    assert loaded.sum() > 100
    E, nu = s["contact_E_Pa"], s["contact_nu"]
    for i, w, side, k in list(zip(*np.nonzero(loaded)))[::17]:
        args = [float(ser[f][i, w, side, k]) for f in ("a", "b", "fn", "xi", "eta", "phi")]
        r = wheelrail.creep_forces(*args, mu=scn.mu, E=E, nu=nu, method=method,
                                   grid=tuple(scn.grid), **options)
        got = [float(ser[f][i, w, side, k]) for f in ("fx", "fy", "mz")]
        np.testing.assert_allclose(got, [r.fx, r.fy, r.mz], rtol=1e-9, atol=1e-9 * args[2])


def test_every_method_of_the_callback_is_checked_here():
    """Each method of wheelrail.kernels.CREEP_METHODS the callback dispatches on is in the
    comparison above (exact: tests/sim/test_exact_coupling.py; none: no tangential force), so a
    method added without a branch cannot pass unnoticed (a branch-less id gives NaN and stops
    the run)."""
    from wheelrail.kernels import CREEP_METHODS
    checked = {m for m, _, _ in PARAMS}
    assert {m.name for m in CREEP_METHODS} - {"none", "exact"} == checked


def test_the_marches_differ_and_a_bad_one_is_refused():
    base = scenario.load(SC / "study_0.40.toml").replace(duration_s=0.3)
    a = runner.run(base.validate(), None, record=False)[1]
    b = runner.run(base.replace(march="second-order").validate(), None, record=False)[1]
    assert not np.allclose(np.nan_to_num(a["fy"]), np.nan_to_num(b["fy"]))
    with pytest.raises(ValueError, match=r"march must be one of \('projection', 'second-order'\).*got 'x'"):
        base.replace(march="x").validate()


def test_a_march_without_fastsim_is_refused():
    base = scenario.load(SC / "study_0.40.toml")
    with pytest.raises(ValueError, match=r"march = 'second-order' applies to method 'fastsim'.*got method 'linear'"):
        base.replace(method="linear", march="second-order").validate()


@pytest.mark.parametrize("method", ["fastsim-modified", "polach", "fastrip", "exact-table"])
def test_a_flexibility_the_method_fixes_is_refused(method):
    base = scenario.load(SC / "study_0.40.toml")
    with pytest.raises(ValueError, match=rf"flexibility = 'single' applies to method 'fastsim'.*got method '{method}'"):
        base.replace(method=method, flexibility="single").validate()
    with pytest.raises(ValueError, match=r"flexibility = 'single' applies.*contact 'stripes'"):
        base.replace(contact="stripes", flexibility="single").validate()
