"""Shared test fixtures: the reference material in ../shared/ (skip, saying why, where absent),
the session's contact-table cache, the order of the packages and the callback's precompilation."""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


def shared_path(*parts: str) -> pathlib.Path:
    """Path into ../shared/; skips the calling test when it is not there."""
    p = SHARED.joinpath(*parts)
    if not p.exists():
        pytest.skip(f"{p} is absent: the shared reference material (../shared/) is not beside this clone")
    return p


@pytest.fixture
def shared():
    return shared_path


@pytest.fixture(scope="session", autouse=True)
def table_cache(tmp_path_factory):
    """One on-disk contact-table cache for the test session (sim/own_profiles.py), never the
    user's: a table built from profile files by one test is loaded by the next."""
    d = tmp_path_factory.mktemp("table_cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SIM_CACHE_DIR", str(d))
        yield d


# numba compiles the force callback and everything it calls (every creep-force method) in about
# three minutes on a fresh clone, one core. A second process compiles it into numba's on-disk
# cache while this one runs the library's and the models' tests, which do not need it; the
# simulation's and the figures' tests come last and load it from the cache (or compile it
# themselves if it is not there yet). Where the cache is warm the helper only loads it (a few
# seconds). It decides no result: its output is discarded, and a failure there surfaces in the
# tests that use the callback. WHEELRAIL_TEST_PRECOMPILE=0 turns it off.
_ORDER = ("wheelrail", "models", "sim", "viz")
_WARM = ("from sim import coupling, stepping; coupling.load_callback(); stepping.warm_up()")


def _precompile(config, items) -> None:
    """Start the helper when a test that needs the callback is selected (and it is not off)."""
    if os.environ.get("WHEELRAIL_TEST_PRECOMPILE", "1") == "0" or config.option.collectonly:
        return
    if any(_rank(it) in (_ORDER.index("sim"), _ORDER.index("viz")) for it in items):
        config._precompile = subprocess.Popen(
            [sys.executable, "-c", _WARM], cwd=REPO, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)


def pytest_sessionfinish(session):
    p = getattr(session.config, "_precompile", None)
    if p is not None and p.poll() is None:
        p.terminate()
        p.wait()


def _rank(item) -> int:
    try:
        parts = pathlib.Path(str(item.path)).resolve().relative_to(REPO / "tests").parts
    except ValueError:              # not under tests/ (e.g. a doctest): with the last
        return len(_ORDER)
    return _ORDER.index(parts[0]) if parts[0] in _ORDER else len(_ORDER)


def pytest_collection_modifyitems(session, config, items):
    """The library's and the models' tests first, then the simulation's and the figures' (a
    stable sort: the order within a package unchanged)."""
    items.sort(key=_rank)
    _precompile(config, items)
