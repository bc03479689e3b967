"""Harmonic balance against time integration on the single-mesh pair and the seed 000 herringbone pair."""

import json
import numpy as np
import pytest

from gearbox_mbs.reduced.continuation import ContinuationSettings, continue_frc, segment_crossings
from gearbox_mbs.reduced.harmonic_balance import HarmonicBalance
from gearbox_mbs.reduced.pair_models import HerringbonePairParameters, SdofPairParameters
from gearbox_mbs.reduced.time_sweep import sweep_rk4, sweep_solve_ivp


def _branch_points(br, om):
    """Amplitudes and stability of all branch crossings of Ω = om (linear interpolation)."""
    return [(br.amplitude[i] + w * (br.amplitude[i + 1] - br.amplitude[i]), bool(br.stable[i] and br.stable[i + 1]))
            for i, w in segment_crossings(br, om)]


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_sdof_coexisting_hb_orbits_attract_or_repel_like_solve_ivp():
    """In the multi-valued interval: perturbed stable HB orbits return to themselves under solve_ivp
    (same amplitude within 1 %), the perturbed unstable one leaves to a stable one."""
    hb = HarmonicBalance(SdofPairParameters().system(), 11)
    br = continue_frc(hb, 0.6, 1.2)
    assert len(br.folds) == 2
    om = 0.86
    pts = _branch_points(br, om)
    assert len(pts) == 3 and [s for _, s in pts].count(True) == 2
    stable_amps = [a for a, s in pts if s]
    for amp, stable in pts:
        X, info = hb.solve(om, br.X[np.argmin(np.abs(br.amplitude - amp) + 10 * np.abs(br.omega - om))])
        assert info["converged"]
        z0 = hb.state_at_zero(X) * 1.03  # 3 % perturbation of the whole state
        sw = sweep_solve_ivp(hb.system, [om], n_transient=40, n_record=2, z0=z0, rtol=1e-8, atol=1e-10,
                             measure="half-pp")
        dyn = hb.amplitude(X, measure="half-pp")
        if stable:
            # 1 % on the dynamic part (half peak-to-peak), not on max|δ| with its static share
            assert abs(sw.amplitude[0] - dyn) < 0.01 * dyn
        else:
            stable_dyn = [hb.amplitude(hb.solve(om, br.X[np.argmin(np.abs(br.amplitude - a) + 10 * np.abs(br.omega - om))])[0],
                                       measure="half-pp") for a in stable_amps]
            assert min(abs(sw.amplitude[0] - a) for a in stable_dyn) < 0.01 * sw.amplitude[0]
            assert abs(sw.amplitude[0] - dyn) > 0.02 * dyn


def test_pair_hb_matches_solve_ivp_on_the_stable_branch():
    p = HerringbonePairParameters()
    hb = HarmonicBalance(p.system(), 11)
    om = 1.0  # single-valued, in the impact regime (the teeth separate)
    X, info = hb.solve(om)
    assert info["converged"]
    assert hb.mesh_deflection(X).min() < 1.0  # contact loss occurs: the backlash is active
    sw = sweep_solve_ivp(hb.system, [om], n_transient=35, n_record=2, rtol=1e-8, atol=1e-10)
    for measure in ("max", "half-pp"):
        sw_amp = sweep_solve_ivp(hb.system, [om], n_transient=0, n_record=2, z0=sw.final_state,
                                 measure=measure, rtol=1e-8, atol=1e-10).amplitude[0]
        assert abs(sw_amp - hb.amplitude(X, measure)) < 0.01 * hb.amplitude(X, measure)


def test_frc_cli_no_impact_peak_equals_linear_resonance(tmp_path, capsys):
    from gearbox_mbs.cli import main

    zeta, fm, fa = 0.05, 2.0, 0.05
    args = ["frc", "--model", "sdof", "--zeta", str(zeta), "--fm", str(fm), "--fa", str(fa), "--harmonics", "3",
            "--omega-min", "0.5", "--omega-max", "1.5", "--max-domega", "0.001", "--json",
            "--plot", str(tmp_path / "frc.png")]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    peak = fa / (2 * zeta * np.sqrt(1 - zeta ** 2))  # linear peak at Ω = √(1 − 2ζ²)
    # seed measure max|δ| = backlash 1 + mean load + dynamic amplitude; curve sampled every ΔΩ ≤ 1e-3
    assert abs(out["max_amplitude"] - (1 + fm + peak)) < 1e-3 * peak
    assert abs(out["omega_at_max"] - np.sqrt(1 - 2 * zeta ** 2)) < 2e-3
    assert out["folds"] == [] and all(p["stable"] for p in out["points"])
    assert (tmp_path / "frc.png").stat().st_size > 1000
    assert main(args[:3] + ["--zeta", "-1"]) == 2
    assert "zeta" in capsys.readouterr().err


def test_rk4_sweep_matches_hb_on_sdof_and_pair():
    """Fixed-step RK4 (numba kernel) against HB at single-valued frequencies, state carried over."""
    for params, oms in ((SdofPairParameters(), (0.5, 1.2)), (HerringbonePairParameters(), (0.6, 1.0))):
        hb = HarmonicBalance(params.system(), 11)
        # the 1 % HB/RK agreement on the dynamic part (half peak-to-peak): max|δ| holds the static deflection
        # and the backlash, which both methods share, and would hide a 3× larger error in the vibration
        sw = sweep_rk4(hb.system, oms, steps_per_period=128, n_transient=60, measure="half-pp")
        for om, a, pd in zip(sw.omega, sw.amplitude, sw.period_defect):
            X, info = hb.solve(om)
            assert info["converged"]
            assert abs(a - hb.amplitude(X, measure="half-pp")) < 0.01 * a
            assert pd < 1e-3  # settled on a period-1 orbit, like the HB solution


@pytest.mark.slow
def test_floquet_period_doubling_window_shows_period_two_motion_in_rk4():
    """ξ = 0.03: Floquet finds period doublings at Ω ≈ 1.95 and 2.05; RK4 settles on period-1 motion (on
    the HB orbit) outside the window and leaves it inside."""
    hb = HarmonicBalance(HerringbonePairParameters(xi=0.03).system(), 11)
    br = continue_frc(hb, 1.8, 2.3)
    assert len(br.period_doublings) == 2
    lo, hi = sorted(p["omega"] for p in br.period_doublings)
    for om, inside in ((lo - 0.05, False), (0.5 * (lo + hi), True), (hi + 0.08, False)):
        sw = sweep_rk4(hb.system, np.linspace(om - 0.02, om, 3), n_transient=400)
        X, _ = hb.solve(om, br.X[np.argmin(np.abs(br.omega - om))])
        if inside:
            assert sw.period_defect[-1] > 0.1 and abs(sw.amplitude[-1] - hb.amplitude(X)) > 0.05 * hb.amplitude(X)
        else:
            assert sw.period_defect[-1] < 1e-3 and abs(sw.amplitude[-1] - hb.amplitude(X)) < 0.01 * sw.amplitude[-1]


@pytest.mark.slow
def test_pair_rk4_up_down_sweeps_follow_stable_hb_branches_and_jump_at_folds():
    p = HerringbonePairParameters()
    hb = HarmonicBalance(p.system(), 11)
    br = continue_frc(hb, 0.6, 1.1, settings=ContinuationSettings(max_domega=0.002))
    grid = np.round(np.arange(0.70, 0.951, 0.005), 6)
    up = sweep_rk4(hb.system, grid, n_transient=200)
    down = sweep_rk4(hb.system, grid[::-1], n_transient=200)
    for sw in (up, down):
        for om, a in zip(sw.omega, sw.amplitude):
            stable = [x for x, s in _branch_points(br, om) if s]
            assert min(abs(a - x) for x in stable) < 0.01 * a  # on a stable HB branch within 1 %
    folds = sorted(f["omega"] for f in br.folds)
    jump_up = np.argmax(np.abs(np.diff(up.amplitude)))
    jump_down = np.argmax(np.abs(np.diff(down.amplitude)))
    # up sweep falls off the upper branch at its right-most fold, down sweep jumps up at the left-most
    assert up.omega[jump_up] <= folds[-1] <= up.omega[jump_up + 1]
    assert down.omega[jump_down + 1] <= folds[0] <= down.omega[jump_down]


@pytest.mark.slow
def test_rk4_numba_and_numpy_paths_agree():
    from gearbox_mbs.reduced import time_sweep as ts
    s = HerringbonePairParameters().system()
    z0 = ts.contact_state(s, 0.9)
    rec1 = np.empty((2 * 64, 2))
    rec2 = np.empty((2 * 64, 2))
    a = ts._kernel()(z0.copy(), 0.9, 5, 64, 2, *ts._arrays(s, 64), rec1)
    b = ts._rk4_periods(z0.copy(), 0.9, 5, 64, 2, *ts._arrays(s, 64), rec2)
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12) and np.allclose(rec1, rec2, atol=1e-12)


def test_frc_cli_singular_start_is_one_line_naming_the_frequency(capsys):
    from gearbox_mbs.cli import main

    # undamped linear pair started exactly at its resonance Ω = 1: the HB operator is singular
    args = ["frc", "--model", "sdof", "--zeta", "0", "--backlash", "0", "--harmonics", "2",
            "--omega-min", "1", "--omega-max", "1.1", "--json"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "omega" in err
