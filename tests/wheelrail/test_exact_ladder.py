"""The element-ratio ladder of the time loop's exact solver (wheelrail.exact._ladder):
interpolated tables and pressure against the tables and NORM solved at the call's own ratio.

References: the direct solve of the same discrete problem (NORM to 1e-13, TANG to 1e-11), and a
convergence study in the ladder's spacing (rungs solved tight; the even rungs form the ladder
of twice the spacing; cubic interpolation errs as delta^4, so doubling it must multiply the
error by about 16, and by at least 8 here, where the error is above rounding)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wheelrail.exact import _hertz_contact as HC
from wheelrail.exact import _ladder as LD
from wheelrail.exact import _influence_kernels as IK
from wheelrail.exact import _tangential_kernels as TK
from wheelrail.exact import _workspace as WK
from wheelrail.exact._influence_kernels import kernel_tables

NU = 0.28
G = 8.0e10
MU = 0.3


def test_fft_box_of_a_pressure_is_the_contact_lists_box():
    # the ladder's FFT box comes from the pressure's bounding box without the contact list:
    # the same box as TANG's from its list, on random sparse and full patterns, with and
    # without the grid's spectra, and for a pressure without any contact element
    rng = np.random.default_rng(7)
    for mx, my in ((20, 20), (16, 24), (5, 3)):
        for fill in (0.0, 0.02, 0.3, 1.0):
            pn = np.where(rng.random((mx, my)) < fill, rng.random((mx, my)), -1.0)
            ii, jj, _ = WK._contact_list(pn > 0.0)
            for grid_spectra in (False, True):
                assert TK.fft_box_of(pn, grid_spectra) == TK._fft_box(ii, jj, mx, my, grid_spectra)


def _direct(a, b, fn, mx, my, margin):
    """Tables and NORM at the call's own element ratio (NORM to 1e-13)."""
    tabs = kernel_tables(mx, my, (b * mx) / (a * my), NU, False)
    pn = np.zeros((mx, my))
    assert HC.hertz_pressure(a, b, fn, G, NU, margin, tabs[1], pn, 1e-13)
    return tabs[0], pn


def _interpolated(a, b, fn, mx, my, margin, step):
    """Pressure and Bnear interpolated as the ladder does, on its rungs ``step`` apart (1: the
    ladder's own spacing, 2: its even rungs, the ladder of twice the spacing), each rung solved
    tight (NORM to 1e-13) so that only the interpolation errs; and whether those rungs differ in
    their contact sets (a stencil the time loop declines)."""
    r = (b * mx) / (a * my)
    u = math.log(r) / (step * LD.LADDER_DELTA)
    k = math.floor(u)
    c = LD.stencil_weights(u - k)
    L = np.zeros(LD.rung_len(mx, my))
    P = np.zeros((mx, my))
    B = 0.0
    sets = []
    for t in range(LD.STENCIL):
        assert HC._fill_rung(L, 0, step * (k - 1 + t), NU, mx, my, margin, 1e-13)
        hdr, Bn, Pk = LD.rung_views(L, 0, mx, my)
        P = P + c[t] * Pk
        B = B + c[t] * Bn
        sets.append(Pk > 0.0)
    P = np.maximum(P, 0.0)
    dx, dy, _, _ = HC.hertz_grid(a, b, mx, my, margin)
    return B, P * fn / (P.sum() * dx * dy), any((q != sets[0]).any() for q in sets)


def _supports_differ(W, a, b, mx, my):
    """Whether the rungs around the call's ratio differ in their contact sets."""
    k, w, ok = LD.ladder_position(a, b, mx, my)
    L = WK.ladder_of(W, mx, my)
    sets = []
    for s in range(LD.LADDER_SLOTS):
        hdr, Bn, P = LD.rung_views(L, s, mx, my)
        if hdr[4] == 1.0 and k - 1 <= hdr[0] <= k + 2:
            sets.append(P > 0.0)
    assert len(sets) == LD.STENCIL
    return any((s != sets[0]).any() for s in sets)


def _tang(a, b, fn, xi, eta, phi, Bnear, pn, margin):
    mx, my = pn.shape
    px, py = np.zeros((mx, my)), np.zeros((mx, my))
    DX, DF, Mt, st, W = WK.new_workspace(mx, my, 20)
    e = np.empty((0, 0), dtype=np.complex128)
    r = HC.solve_hertz_nb(a, b, fn, xi, eta, phi, MU, G, NU, margin, Bnear, e, e, e, e, pn.copy(),
                          px, py, DX, DF, Mt, st, W[:WK.WS_WROWS], False, 1e-11, 20000, 3.0, 20,
                          1.0 / 6.0)
    assert r[5]
    return np.array([r[0], r[1], r[2] / math.sqrt(a * b)])


@pytest.mark.parametrize("grid", [(20, 20), (16, 24)])
def test_ladder_interpolation_converges(grid):
    mx, my = grid
    margin = max(0.1, 2.0 / min(mx, my))
    rng = np.random.default_rng(7)
    worst_p = worst_p1 = worst_p2 = worst_f = 0.0
    declined = 0
    for n in range(24):
        ratio = math.exp(rng.uniform(math.log(0.05), math.log(20.0)))
        a = 5e-3
        b = a * ratio
        fn = float(np.exp(rng.uniform(math.log(1e2), math.log(2e5))))
        Bd, pd = _direct(a, b, fn, mx, my, margin)
        W = WK.new_workspace(mx, my, 20)[4]
        pn = np.zeros((mx, my))
        Bl = HC.ladder_start(W, a, b, fn, mx, my, NU, margin, pn)
        if Bl.shape[0] == 0:
            # declined: the stencil's rungs differ in their contact sets (a kink), pn is the
            # interpolation, NORM's start
            declined += 1
            assert _supports_differ(W, a, b, mx, my), (n, ratio)
            assert np.abs(pn - pd).max() <= 1e-2 * pd.max()
            continue
        # the interpolation alone, at the ladder's spacing and at twice it
        B1, p1, _ = _interpolated(a, b, fn, mx, my, margin, 1)
        B2, p2, kink2 = _interpolated(a, b, fn, mx, my, margin, 2)
        e1, e2 = (np.abs(q - pd).max() / pd.max() for q in (p1, p2))
        eb1, eb2 = (np.abs(q - Bd).max() / np.abs(Bd).max() for q in (B1, B2))
        # (floors where the delta^4 law is below what the references resolve: the pressure's
        # NORM 1e-13 and the tables' rounding, about 1e-11 of p_max; the kernel is smooth in r
        # everywhere, the pressure where the coarse stencil spans no kink)
        if not kink2:
            assert e1 <= max(e2 / 8.0, 3e-11), (n, ratio, e1, e2)
            worst_p1, worst_p2 = max(worst_p1, e1), max(worst_p2, e2)
        assert eb1 <= max(eb2 / 8.0, 1e-11), (n, ratio, eb1, eb2)
        assert np.abs(Bl - B1).max() <= 1e-14 * np.abs(B1).max()    # the same kernel
        # the time loop's ladder: its rungs solved to NORM's 1e-10 from their neighbours, and
        # the box spectra it left in W's cache for TANG: those of its kernel, found as current
        ep = np.abs(pn - pd).max() / pd.max()
        ii, jj, _ = WK._contact_list(pn > 0.0)
        box = TK._fft_box(ii, jj, mx, my, False)[:6]
        assert TK.fft_box_of(pn, False)[:6] == box        # the ladder's box, from the pressure
        data, same = WK.box_cache(Bl, mx, my, *box, W)
        assert same
        ref = IK._box_spectra(Bl, mx, my, *box[2:])
        assert np.abs(data - ref).max() <= 1e-12 * np.abs(ref).max()
        worst_p = max(worst_p, ep)
        xi, eta = rng.normal(0.0, 1e-3, 2)
        phi = rng.normal(0.0, 0.5)
        fd = _tang(a, b, fn, xi, eta, phi, Bd, pd, margin)
        fl = _tang(a, b, fn, xi, eta, phi, Bl, pn, margin)
        worst_f = max(worst_f, np.abs(fl - fd).max() / (MU * fn))
    # far below TANG's tolerance (forces of warm and cold solves differ by up to ~3e-7 mu fn);
    # the bounds of the docs (docs/validation/exact.md, "In the time loop")
    assert worst_p <= 2e-9 and worst_f <= 1e-9, (worst_p, worst_p1, worst_p2, worst_f)
    print(f"ladder {grid}: interpolation {worst_p1:.1e} (twice the spacing {worst_p2:.1e}), the "
          f"ladder's pressure {worst_p:.1e}, forces {worst_f:.1e} mu fn, {declined} of 24 declined")
    # the ladder serves most ratios (each declined call costs its own tables and NORM)
    assert declined <= 6, declined


def test_ladder_result_depends_on_what_the_cache_held_only_within_norms_tolerance():
    """A rung is a function of its index alone to a few times its NORM tolerance (1e-10; NORM
    starts from the kept neighbours, so the start depends on what is kept): the same call on a
    fresh workspace and on one that has visited nearby ratios (other neighbours kept, so other
    starts) gives the same kernel and spectra bitwise and the same pressure within 1e-9 of its
    maximum, though not bitwise."""
    mx = my = 20
    margin = 0.1
    a, b, fn = 6e-3, 4.1e-3, 5e4
    outs = []
    for visits in ([], [0.3, 2.0, 0.66, 0.7, 0.69]):
        W = WK.new_workspace(mx, my, 20)[4]
        pn = np.zeros((mx, my))
        for r in visits:
            HC.ladder_start(W, a, a * r, fn, mx, my, NU, margin, pn)
        W[WK._R_CACHE:WK.WS_WROWS] = 0.0            # the spectra cache: forming them again
        B = HC.ladder_start(W, a, b, fn, mx, my, NU, margin, pn)
        outs.append((pn.copy(), B, W[WK._R_CACHE:WK.WS_WROWS].copy()))
    np.testing.assert_array_equal(outs[0][1], outs[1][1])
    np.testing.assert_array_equal(outs[0][2], outs[1][2])
    d = np.abs(outs[0][0] - outs[1][0]).max()
    assert 0.0 < d <= 1e-9 * outs[0][0].max()


def test_ladder_declines_what_it_cannot_serve():
    mx = my = 20
    pn = np.zeros((mx, my))
    W = WK.new_workspace(mx, my, 20)[4]
    for a, b, fn in ((6e-3, math.nan, 5e4), (6e-3, 0.0, 5e4), (6e-3, -1e-3, 5e4),
                     (1e-30, 1.0, 5e4), (6e-3, 4e-3, math.nan), (6e-3, 4e-3, math.inf)):
        assert HC.ladder_start(W, a, b, fn, mx, my, NU, 0.1, pn).shape[0] == 0
        assert not pn.any()
    # a non-finite load is an error (NaN forces), never zeros or a finite guess
    from wheelrail import kernels as K
    ws = (np.zeros((mx, my)), np.zeros((mx, my)), np.zeros((mx, my))) \
        + K.new_workspace(mx, my, K.TOTALS_MEMORY)
    for fn in (math.nan, math.inf):
        assert np.isnan(K.exact_totals_ws(6e-3, 4e-3, fn, 1e-3, 0.0, 0.1, MU, G, NU, mx, my,
                                          *ws)).all()
    # TANG's rows alone (the stateless exact_totals): no ladder
    assert HC.ladder_start(W[:WK.WS_WROWS], 6e-3, 4e-3, 5e4, mx, my, NU, 0.1, pn).shape[0] == 0


def test_a_declined_stencil_solves_its_own_tables_and_norm():
    """Where the stencil's rungs differ in their contact sets, exact_totals_ws forms the call's
    own tables and solves NORM (from the interpolation): the same discrete problem as the
    stateless exact_totals, so the same forces to TANG's tolerance (1e-6 mu fn, as the time
    loop's other tests) and NORM's pressure to its tolerance."""
    from wheelrail import kernels as K
    mx = my = 20
    margin = 0.1
    a, fn = 6e-3, 5e4
    W = WK.new_workspace(mx, my, 20)[4]
    pn = np.zeros((mx, my))
    found = None
    for r in np.exp(np.linspace(math.log(0.5), math.log(2.0), 400)):
        pn[:] = 0.0
        if HC.ladder_start(W, a, a * r, fn, mx, my, NU, margin, pn).shape[0] == 0:
            found = float(r)
            break
    assert found is not None, "no declined stencil in a/b 0.5-2 (the fall-back goes untested)"
    b = a * found
    assert _supports_differ(W, a, b, mx, my)
    # on a fresh workspace too (the call below declines)
    W2 = WK.new_workspace(mx, my, 20)[4]
    assert HC.ladder_start(W2, a, b, fn, mx, my, NU, margin, pn).shape[0] == 0
    xi, eta, phi = 4e-4, -2e-4, 0.6
    ws = (np.zeros((mx, my)), np.zeros((mx, my)), np.zeros((mx, my))) \
        + K.new_workspace(mx, my, K.TOTALS_MEMORY)
    got = np.array(K.exact_totals_ws(a, b, fn, xi, eta, phi, MU, G, NU, mx, my, *ws))
    ref = np.array(K.exact_totals(a, b, fn, xi, eta, phi, MU, G, NU, mx, my))
    assert np.abs(got - ref)[:2].max() <= 1e-6 * MU * fn
    Bd, pd = _direct(a, b, fn, mx, my, margin)
    assert np.abs(ws[0] - pd).max() <= 1e-6 * pd.max()
