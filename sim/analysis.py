"""Analysis of a lateral wheelset history: growth/decay rate, wavelength, frequency.

Growth rate (1/s): least-squares slope of ``ln |peak|`` against the peak times, over the
half-cycle peaks of the signal (local extrema of ``y`` after removing its mean), skipping the
first half cycle (the release transient) and peaks below ``floor`` (friction lock, noise).
Negative values decay; the amplitude is ``~ exp(rate * t)``. A motion that grows into a limit
cycle is fitted over its growth phase only (peaks up to the first within 10 % of the largest). ``growth_rate_late_per_s`` is the
same fit over the second half of the run only (after the release transient has died out: the
slowest mode, the one that decides stability).

A slow drift (a non-oscillatory mode, e.g. the whole vehicle creeping sideways when there is no
friction) is removed first by :func:`detrend`.

Period: mean spacing of successive up-crossings of the mean level (linear interpolation);
frequency ``1 / period``, wavelength ``V * period`` (eq. 12 compares with Klingel's).
"""
from __future__ import annotations

import math

import numpy as np


def crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times of up-crossings of zero (linear interpolation)."""
    s = np.sign(y)
    idx = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    t0, t1, y0, y1 = t[idx], t[idx + 1], y[idx], y[idx + 1]
    return t0 - y0 * (t1 - t0) / (y1 - y0)


def peaks(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-cycle peaks (t_k, |y_k|): the largest |y| between successive zero crossings,
    refined between the log samples by a parabola through the three samples around it."""
    s = np.sign(y)
    cut = np.nonzero(s[:-1] != s[1:])[0] + 1
    tk, ak = [], []
    for seg_t, seg_y in zip(np.split(t, cut)[1:-1], np.split(y, cut)[1:-1]):  # complete half waves
        if seg_y.size == 0:
            continue
        a = np.abs(seg_y)
        i = int(np.argmax(a))
        tpk, apk = seg_t[i], a[i]
        if 0 < i < a.size - 1:
            # parabola through the three samples around the maximum: the peak between samples
            den = a[i - 1] - 2.0 * a[i] + a[i + 1]
            if den < 0.0:
                u = 0.5 * (a[i - 1] - a[i + 1]) / den
                tpk = seg_t[i] + u * (seg_t[i + 1] - seg_t[i - 1]) / 2.0
                apk = a[i] - 0.25 * (a[i - 1] - a[i + 1]) * u
        tk.append(tpk)
        ak.append(apk)
    return np.array(tk), np.array(ak)


def detrend(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Remove slow drift: subtract the running mean over one oscillation period.

    The period is estimated from the up-crossings of the velocity dy/dt (the derivative does
    not see a slow drift). Without an oscillation the mean of the second half is removed.
    """
    if y.size < 16:
        return y - np.mean(y)
    v = np.gradient(y, t)
    tc = crossings(t, v - np.median(v))
    if tc.size < 3:
        return y - np.mean(y[y.size // 2:])
    period = float(np.median(np.diff(tc)))
    dt = float(np.median(np.diff(t)))
    w = int(round(period / dt))
    if w < 3 or w > y.size // 2:
        return y - np.mean(y[y.size // 2:])
    kern = np.ones(w) / w
    mean = np.convolve(y, kern, mode="same")
    half = w // 2
    mean[:half] = mean[half]                # edges: hold the first/last full-window mean
    mean[-half:] = mean[-half - 1]
    return y - mean


def oscillation(t: np.ndarray, y: np.ndarray, V: float, *, floor: float = 2e-6) -> dict:
    """growth_rate_per_s, frequency_hz, wavelength_m, n_peaks for one lateral history."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    res = {"growth_rate_per_s": math.nan, "growth_rate_late_per_s": math.nan, "frequency_hz": math.nan,
           "wavelength_m": math.nan, "n_peaks": 0}
    if y.size < 8:
        return res
    yc = detrend(t, y)
    tc = crossings(t, yc)
    if tc.size >= 2:
        period = float(np.mean(np.diff(tc)))
        res["frequency_hz"] = 1.0 / period
        res["wavelength_m"] = V * period
    tk, ak = peaks(t, yc)
    if tk.size > 1:
        tk, ak = tk[1:], ak[1:]
    keep = ak > floor
    res["n_peaks"] = int(np.count_nonzero(keep))
    if np.count_nonzero(keep) >= 2:
        tk, ak = tk[keep], ak[keep]
        # a motion that grows into a limit cycle (flange, bump stops): fit the growth phase only,
        # up to the first peak within 10 % of the largest
        grow = tk.size
        if ak.max() > 1.5 * ak[0]:
            grow = max(2, int(np.argmax(ak >= 0.9 * ak.max())) + 1)
        res["growth_rate_per_s"] = float(np.polyfit(tk[:grow], np.log(ak[:grow]), 1)[0])
        late = tk >= t[0] + 0.5 * (t[-1] - t[0])
        if np.count_nonzero(late) >= 3:
            res["growth_rate_late_per_s"] = float(np.polyfit(tk[late], np.log(ak[late]), 1)[0])
    elif tk.size >= 2:
        # fewer than two peaks above the floor: the motion died out (friction lock) -> decay
        # measured from the first peak to the floor reached
        res["growth_rate_per_s"] = float(math.log(max(ak[-1], 1e-12) / max(ak[0], 1e-12)) /
                                         max(tk[-1] - tk[0], 1e-9))
    return res


def rms_growth(t: np.ndarray, y: np.ndarray, *, window_s: float = 2.0, start_frac: float = 0.5,
               floor: float = 1e-7) -> float:
    """Growth rate (1/s) of the windowed RMS of ``y`` over the run's last part.

    ``y`` is cut into full windows of ``window_s``; each window's mean is removed (a slow drift
    does not count) and its RMS taken; the result is the least-squares slope of ``ln RMS``
    against the window centres, over the windows that start at or after ``start_frac`` of the
    run. For a sum of modes ``sum_k c_k exp(s_k t)`` it tends to the largest ``Re s_k`` among
    the excited modes once the others have died out; unlike the peak fit of
    :func:`oscillation` it needs no clean single-frequency signal. Windows whose RMS is below
    ``floor`` (the motion has died out; what is left is rounding noise of random slope) are
    left out, and ``-inf`` is returned when all are. NaN when fewer than three full windows are
    available: the run is too short (it needs ``(3 window_s) / (1 - start_frac)`` seconds).
    """
    if not 0.0 <= start_frac < 1.0:
        raise ValueError(f"start_frac must be in [0, 1), got {start_frac!r}")
    if not window_s > 0.0:
        raise ValueError(f"window_s must be > 0 s, got {window_s!r}")
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    if t.size < 8:
        return math.nan
    t0, t1 = float(t[0]), float(t[-1])
    edges = np.arange(t0 + start_frac * (t1 - t0), t1 - window_s + 1e-9, window_s)
    if edges.size < 3:
        return math.nan
    tc, lr = [], []
    for a in edges:
        sel = (t >= a) & (t < a + window_s)
        if np.count_nonzero(sel) < 4:
            continue
        seg = y[sel] - np.mean(y[sel])
        r = float(np.sqrt(np.mean(seg * seg)))
        if r > floor:
            tc.append(a + 0.5 * window_s)
            lr.append(math.log(r))
    if not tc:
        return -math.inf
    if len(tc) < 3:
        return math.nan
    return float(np.polyfit(tc, lr, 1)[0])


def klingel_wavelength(r0: float, l0: float, conicity: float) -> float:
    """Klingel's kinematic wavelength, eq. 12 (:func:`wheelrail.analytic.klingel_wavelength`)."""
    from wheelrail.analytic import klingel_wavelength as _klingel

    return _klingel(r0, l0, conicity)


def wheel_forces(ser: dict) -> tuple[np.ndarray, np.ndarray]:
    """Vertical load ``Q`` and lateral force ``Y`` (N) of the rail on every wheel, ``[t, w, s]``.

    Summed over all contacts of the wheel: the table's two points (``fn``, ``fy``, ``gamma`` of
    the run schema, ``[t, w, s, k]``) and the third point the coupling adds where the two slots
    hide one (``fn_hidden``, ``fy_hidden``, ``gamma_hidden``, ``[t, w, s]``; absent in older
    runs, then taken as none). Each contact's force on the wheel is ``fy y + fn n`` with the
    normal ``n = (0, -sin gamma, cos gamma)`` on the left wheel (s = 0), ``(0, +sin gamma,
    cos gamma)`` on the right and ``y = n x x`` (docs/conventions.md, "Forces on the wheel"):
    ``Y = fy cos gamma + fn n_y``, ``Q = fn cos gamma - fy n_y`` (track axes, ``Y`` positive to
    the left). A point without contact contributes 0; a wheel with no finite value at all (an
    unused wheelset's NaN rows) gives NaN.
    """
    def parts(fn, fy, gam, s_axis):
        fn = np.asarray(fn, float)
        fy = np.asarray(fy, float)
        gam = np.asarray(gam, float)
        sgn = np.where(np.arange(2) == 0, -1.0, 1.0)           # n_y = sgn sin(gamma)
        sgn = sgn.reshape((1,) * s_axis + (2,) + (1,) * (fn.ndim - s_axis - 1))
        ny = sgn * np.sin(np.nan_to_num(gam))
        nz = np.cos(np.nan_to_num(gam))
        f = np.nan_to_num(fn)
        t = np.nan_to_num(fy)                  # NaN fy: a failed creep solve applied none
        return f * nz - t * ny, t * nz + f * ny, np.isfinite(fn)

    q, y, ok = parts(ser["fn"], ser["fy"], ser["gamma"], 2)
    Q = q.sum(axis=3)
    Y = y.sum(axis=3)
    seen = ok.any(axis=3)
    if "fn_hidden" in ser:
        qh, yh, okh = parts(ser["fn_hidden"], ser.get("fy_hidden", np.zeros_like(ser["fn_hidden"])),
                            ser.get("gamma_hidden", np.zeros_like(ser["fn_hidden"])), 2)
        Q = Q + qh
        Y = Y + yh
        seen = seen | okh
    Q = np.where(seen, Q, np.nan)
    Y = np.where(seen, Y, np.nan)
    return Q, Y


#: start-up excluded from the wheel-load figures (s): the wheelsets start on the mean approach
#: of their two wheels, a +-19 % release bounce at ~180 Hz that the contact damping takes out
#: within ~50 ms (tests/sim/test_wheel_load.py; study_0.18 logged every 10 ms: dQ/Q0 0.134 in
#: the first 20 ms, <= 0.056 after); 0.1 s leaves twice that
STARTUP_S = 0.1


def wheel_load_summary(ser: dict, static_load: float, n_wheelsets: int,
                       skip_s: float = 0.0) -> dict:
    """Wheel-load figures of a run from :func:`wheel_forces` (all contacts, the hidden one too).

    ``min_wheel_load_N`` / ``max_wheel_load_N``: extremes of ``Q`` over the wheels and samples
    (0: a wheel lifted); ``max_load_change_ratio``: ``max |Q - Q0| / Q0`` with ``Q0`` =
    ``static_load`` (EN 14363's dQ/Q0); ``max_y_over_q``: ``max |Y| / Q`` over the samples with
    ``Q > 0.1 Q0`` (Nadal's quotient; a nearly unloaded wheel's ratio means nothing).
    ``static_load`` in N (> 0); ``n_wheelsets`` wheelsets of the run's arrays are used; samples
    with ``ser["t"] < skip_s`` (s, >= 0; the start-up, :data:`STARTUP_S`) are left out.
    """
    if not (static_load > 0.0 and math.isfinite(static_load)):
        raise ValueError(f"static_load must be a finite load > 0 N, got {static_load!r}")
    if n_wheelsets not in (1, 2):
        raise ValueError(f"n_wheelsets must be 1 or 2, got {n_wheelsets!r}")
    if not (skip_s >= 0.0 and math.isfinite(skip_s)):
        raise ValueError(f"skip_s must be a finite time >= 0 s, got {skip_s!r}")
    Q, Y = wheel_forces(ser)
    Q = Q[:, :n_wheelsets]
    Y = Y[:, :n_wheelsets]
    if skip_s > 0.0:
        keep = np.asarray(ser["t"]) >= skip_s
        Q = Q[keep]
        Y = Y[keep]
    nan = {"min_wheel_load_N": math.nan, "max_wheel_load_N": math.nan,
           "max_load_change_ratio": math.nan, "max_y_over_q": math.nan}
    if not np.any(np.isfinite(Q)):
        return nan
    loaded = np.isfinite(Q) & (Q > 0.1 * static_load)
    yq = np.abs(Y[loaded]) / Q[loaded]
    return {"min_wheel_load_N": float(np.nanmin(Q)), "max_wheel_load_N": float(np.nanmax(Q)),
            "max_load_change_ratio": float(np.nanmax(np.abs(Q - static_load)) / static_load),
            "max_y_over_q": float(yq.max()) if yq.size else math.nan}
