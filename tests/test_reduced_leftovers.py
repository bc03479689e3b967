"""Reduced (lumped) models: fold location on short branches, partial cell maps, the numba fallback warning,
basin/bifurcation CLI argument checks, the lumped pair's dead zone, the RK4 sweep kernel factory."""

import numpy as np
import pytest

from gearbox_mbs.reduced.continuation import ContinuationSettings, _locate_folds, continue_frc
from gearbox_mbs.reduced.harmonic_balance import FourierSeries, HarmonicBalance, PeriodicSystem


def _duffing(zeta=0.05, gamma=0.1, force=0.2):
    """x'' + 2ζx' + x + γx³ = F cos τ (cubic restoring law through the generic periodic system)."""
    return PeriodicSystem(M=[[1.0]], C=[[2 * zeta]], K=[[1.0]], W=[[1.0]],
                          k=FourierSeries.from_harmonics(gamma), e=FourierSeries.zeros(1),
                          b=FourierSeries.zeros(1), F=FourierSeries.from_harmonics(0.0, [force]),
                          c_mesh=[0.0], nonlinearity="cubic")


def _duffing_upper_fold(zeta, gamma, F):
    """Ω of the upper (jump-down) fold of the one-harmonic Duffing response
    a²[(1 − Ω² + ¾γa²)² + (2ζΩ)²] = F²: the largest Ω with three positive roots a², bisected to 1e-12."""
    def n_roots(om):
        sig = 1 - om ** 2
        r = np.roots([9 / 16 * gamma ** 2, 1.5 * gamma * sig, sig ** 2 + (2 * zeta * om) ** 2, -F ** 2])
        return int(np.count_nonzero((np.abs(r.imag) < 1e-9 * np.abs(r)) & (r.real > 0)))
    a, b = 1.115, 1.5  # three solutions at 1.115 (inside the hysteresis band 1.110–1.119), one at 1.5
    assert n_roots(a) == 3 and n_roots(b) == 1
    while b - a > 1e-12:
        c = 0.5 * (a + b)
        a, b = (c, b) if n_roots(c) == 3 else (a, c)
    return 0.5 * (a + b)


def test_fold_crossed_by_the_only_step_of_a_two_point_branch_is_reported():
    zeta, gamma, F = 0.05, 0.1, 0.2
    hb = HarmonicBalance(_duffing(zeta, gamma, F), 1)
    # upper branch up to Ω = 1.1158, just below the upper fold (analytic Ω_f ≈ 1.1194)
    approach = continue_frc(hb, 0.5, 1.1158, settings=ContinuationSettings(max_domega=0.005), stability=False)
    assert approach.status == "ok" and not approach.folds
    # one arclength step of 0.5 over the fold, then stop: a branch of two points (used to raise IndexError)
    st = ContinuationSettings(ds=0.5, ds_max=1.0, max_domega=1.0, max_steps=1)
    br = continue_frc(hb, approach.omega[-1], 2.5, X0=approach.X[-1], settings=st, stability=False)
    assert br.omega.size == 2 and len(br.folds) == 1
    f = br.folds[0]
    # a fold is an Ω extremum of the curve: the located one lies beyond both points (upper fold)...
    assert f["omega"] >= br.omega.max()
    # ...and within the tolerance used for three-point parabola folds (1e-3 in Ω) of the analytic fold
    assert f["omega"] == pytest.approx(_duffing_upper_fold(zeta, gamma, F), abs=1e-3)
    assert f["index"] == 1 and min(br.amplitude) <= f["amplitude"] <= max(br.amplitude)


@pytest.mark.parametrize("w", [0.2, 0.5, 0.9])
def test_two_point_fold_is_exact_for_a_parabola(w):
    # Ω(s) = Ω_f − c (s − s_f)²: dΩ/ds is linear in s, so the tangent-based estimate is exact (identity)
    om_f, c, h = 1.3, 0.7, 0.4
    s = np.array([0.0, h])
    s_f = w * h
    om = om_f - c * (s - s_f) ** 2
    t = -2 * c * (s - s_f)
    amp = np.array([1.0, 2.0])
    (f,) = _locate_folds(s, om, amp, t)
    assert f["omega"] == pytest.approx(om_f, abs=1e-14)
    assert f["amplitude"] == pytest.approx(1.0 + w, abs=1e-14)  # linear in s between the two points


def test_folds_in_the_first_and_last_segment_of_a_three_point_branch_use_the_three_points():
    # Ω(s) = 1 − (s − s_f)² sampled at s = 0, 1, 2 (exact parabola: the vertex through three points is exact)
    s = np.array([0.0, 1.0, 2.0])
    for s_f, i in ((0.5, 1), (1.5, 2)):
        om = 1.0 - (s - s_f) ** 2
        t = -2 * (s - s_f)
        (f,) = _locate_folds(s, om, s.copy(), t)
        assert f["index"] == i and f["omega"] == pytest.approx(1.0, abs=1e-12)
        assert f["amplitude"] == pytest.approx(s_f, abs=1e-12)
