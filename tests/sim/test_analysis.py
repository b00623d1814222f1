"""sim.analysis on synthetic signals whose answer is known in closed form."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim import analysis


def test_rms_growth_of_a_growing_mode_beating_with_a_neutral_one():
    # y = e^(g t) sin(2 pi 1.1 t) + 0.5 sin(2 pi 2.1 t) + slow drift: analytically the growing
    # mode dominates the windowed RMS once e^(g t) >> 0.5, and the mean removed per window
    # takes the drift out. With g = 0.08 1/s over 40 s the second half's slope is g within the
    # bias of the neutral mode's share (0.5 / e^(0.08*20) = 0.1 of the amplitude -> < 0.01 1/s).
    t = np.arange(0.0, 40.0, 0.005)
    g = 0.08
    y = np.exp(g * t) * np.sin(2 * math.pi * 1.1 * t) + 0.5 * np.sin(2 * math.pi * 2.1 * t) + 0.01 * t
    assert analysis.rms_growth(t, y) == pytest.approx(g, abs=0.01)
    # a pure decaying mode: exact up to the window's discretisation of the envelope
    y = np.exp(-0.05 * t) * np.sin(2 * math.pi * 1.3 * t)
    assert analysis.rms_growth(t, y) == pytest.approx(-0.05, abs=2e-3)


def test_rms_growth_needs_three_windows():
    t = np.arange(0.0, 4.0, 0.01)
    assert math.isnan(analysis.rms_growth(t, np.sin(t)))


def test_rms_growth_of_a_motion_that_died_out_and_bad_arguments():
    # below the floor only rounding noise is left, whose slope has a random sign: -inf (decayed)
    t = np.arange(0.0, 20.0, 0.005)
    assert analysis.rms_growth(t, 1e-12 * np.sin(7.0 * t)) == -math.inf
    with pytest.raises(ValueError, match="start_frac"):
        analysis.rms_growth(t, np.sin(t), start_frac=1.0)


def test_lateral_criterion_refuses_runs_too_short_to_measure():
    # three full 2-s windows in the second half need 12 s; the study scenes' 6-s runs must not
    # fall back silently to the wheelset criterion
    import pathlib
    from sim import scenario, stability
    sc = pathlib.Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "study_cone_0.40.toml"
    with pytest.raises(ValueError, match="at least 12 s"):
        stability._is_stable(scenario.load(sc), 27.0, 6.0, "lateral")


def _contacts(n=3):
    """Run-schema contact arrays for n samples, one wheelset used (the second NaN, as a
    single-wheelset run logs it)."""
    ser = {f: np.full((n, 2, 2, 2), np.nan) for f in ("fn", "fy", "gamma")}
    for f in ("fn", "fy", "gamma"):
        ser[f][:, 0] = 0.0
        ser[f + "_hidden"] = np.full((n, 2, 2), np.nan)
        ser[f + "_hidden"][:, 0] = 0.0
    return ser


def test_wheel_forces_resolve_every_contact_into_track_axes():
    # one flange contact on the left wheel: normal (0, -sin g, cos g), lateral axis
    # y = n x x = (0, cos g, sin g) (docs/conventions.md), so by hand
    # Y = fy cos g - fn sin g, Q = fn cos g + fy sin g; on the right wheel n_y = +sin g
    ser = _contacts()
    g, fn, fy = 1.1, 40e3, 12e3
    ser["fn"][:, 0, 0, 1], ser["fy"][:, 0, 0, 1], ser["gamma"][:, 0, 0, 1] = fn, fy, g
    ser["fn"][:, 0, 1, 0], ser["fy"][:, 0, 1, 0], ser["gamma"][:, 0, 1, 0] = fn, fy, g
    # a hidden third point on the right wheel adds its own force
    ser["fn_hidden"][:, 0, 1], ser["gamma_hidden"][:, 0, 1] = 5e3, 0.0
    Q, Y = analysis.wheel_forces(ser)
    assert Q[0, 0, 0] == pytest.approx(fn * math.cos(g) + fy * math.sin(g), rel=1e-12)
    assert Y[0, 0, 0] == pytest.approx(fy * math.cos(g) - fn * math.sin(g), rel=1e-12)
    assert Q[0, 0, 1] == pytest.approx(fn * math.cos(g) - fy * math.sin(g) + 5e3, rel=1e-12)
    assert Y[0, 0, 1] == pytest.approx(fy * math.cos(g) + fn * math.sin(g), rel=1e-12)
    assert np.all(np.isnan(Q[:, 1])) and np.all(np.isnan(Y[:, 1]))     # the unused wheelset


def test_wheel_load_summary_counts_the_hidden_point():
    # a wheel whose load moves from a table slot to the hidden point (a contact jump): the
    # wheel load stays 30 kN; counting the slots only would report 10 kN
    ser = _contacts()
    ser["fn"][:, 0, :, 0] = 30e3
    ser["fn"][1, 0, 0, 0] = 10e3
    ser["fn_hidden"][1, 0, 0] = 20e3
    ser["fy"][:, 0, 0, 0] = 3e3
    out = analysis.wheel_load_summary(ser, 30e3, 1)
    assert out["min_wheel_load_N"] == pytest.approx(30e3)
    assert out["max_load_change_ratio"] == pytest.approx(0.0, abs=1e-12)
    assert out["max_y_over_q"] == pytest.approx(0.1)
    # a lifted wheel: Q = 0, its Y/Q left out
    ser["fn"][2, 0, 1, 0] = 0.0
    out = analysis.wheel_load_summary(ser, 30e3, 1)
    assert out["min_wheel_load_N"] == 0.0 and out["max_load_change_ratio"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="static_load"):
        analysis.wheel_load_summary(ser, 0.0, 1)


def test_wheel_load_summary_leaves_out_the_start_up():
    # a 40 % load spike in the first sample (the release onto the rails) is left out with
    # skip_s past it, and counted without; Q is 30 kN otherwise (the exact answer by hand)
    ser = _contacts(4)
    ser["t"] = np.array([0.0, 0.05, 0.1, 0.2])
    ser["fn"][:, 0, :, 0] = 30e3
    ser["fn"][0, 0, 0, 0] = 42e3
    assert analysis.wheel_load_summary(ser, 30e3, 1)["max_load_change_ratio"] == \
        pytest.approx(0.4)
    out = analysis.wheel_load_summary(ser, 30e3, 1, skip_s=0.05)
    assert out["max_load_change_ratio"] == pytest.approx(0.0, abs=1e-12)
    assert out["max_wheel_load_N"] == pytest.approx(30e3)
    with pytest.raises(ValueError, match="skip_s"):
        analysis.wheel_load_summary(ser, 30e3, 1, skip_s=-1.0)
