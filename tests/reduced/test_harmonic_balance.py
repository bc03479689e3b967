"""Harmonic balance, continuation and Floquet stability against analytic results."""

import numpy as np
import pytest

from helpers import _duffing_roots, duffing
from gearbox_mbs.reduced.backlash import dead_zone, dead_zone_derivative
from gearbox_mbs.reduced.continuation import ContinuationSettings, continue_frc
from gearbox_mbs.reduced.harmonic_balance import HarmonicBalance
from gearbox_mbs.reduced.pair_models import HerringbonePairParameters, SdofPairParameters
from gearbox_mbs.reduced.stability import FloquetAnalyzer, classify


def test_dead_zone_is_continuous_and_derivative_matches_finite_differences():
    b = 0.7
    d = np.linspace(-3, 3, 6001)
    f = dead_zone(d, b)
    assert np.max(np.abs(np.diff(f))) <= 1.0 * (d[1] - d[0]) + 1e-15  # Lipschitz 1: no jump
    away = np.abs(np.abs(d) - b) > 1e-3
    fd = (dead_zone(d + 1e-7, b) - dead_zone(d - 1e-7, b)) / 2e-7
    assert np.allclose(fd[away], dead_zone_derivative(d, b)[away], atol=1e-6)
    assert np.all(dead_zone(d[np.abs(d) <= b], b) == 0.0)


def test_analytic_jacobian_matches_finite_differences():
    hb = HarmonicBalance(HerringbonePairParameters().system(), 5)
    X, info = hb.solve(0.85)
    assert info["converged"]
    R, J, R_om = hb.residual_jacobian(X, 0.85)
    h = 1e-7
    Jfd = np.column_stack([(hb.residual(X + h * ei, 0.85) - R) / h for ei in np.eye(X.size)])
    # sampled backlash force is piecewise linear in X: FD exact unless a sample crosses a kink
    assert np.max(np.abs(J - Jfd)) < 1e-5
    assert np.allclose(R_om, (hb.residual(X, 0.85 + h) - R) / h, atol=1e-5)


def _analytic_folds(zeta, gamma, F, lo, hi):
    """Ω where the number of first-order solutions changes (1 ↔ 3), bisected to 1e-10."""
    grid = np.linspace(lo, hi, 2001)
    n = np.array([len(_duffing_roots(o, zeta, gamma, F)) for o in grid])
    out = []
    for i in np.flatnonzero(np.diff(n)):
        a, b = grid[i], grid[i + 1]
        na = n[i]
        while b - a > 1e-10:
            c = 0.5 * (a + b)
            a, b = (c, b) if len(_duffing_roots(c, zeta, gamma, F)) == na else (a, c)
        out.append(0.5 * (a + b))
    return out


def test_duffing_one_harmonic_matches_analytic_frequency_response_through_folds():
    zeta, gamma, F = 0.05, 0.1, 0.2
    hb = HarmonicBalance(duffing(zeta, gamma, F), 1)
    br = continue_frc(hb, 0.5, 2.5, settings=ContinuationSettings(max_domega=0.005))
    assert br.status == "ok" and len(br.folds) == 2
    a = np.array([hb.harmonic_amplitudes(x)[0, 1] for x in br.X])
    om = br.omega
    # one harmonic with exact AFT (n_time > 4N): HB = the analytic first-order response, identically
    lhs = a ** 2 * ((1 - om ** 2 + 0.75 * gamma * a ** 2) ** 2 + (2 * zeta * om) ** 2)
    assert np.max(np.abs(lhs - F ** 2)) / F ** 2 < 1e-8
    exact = _analytic_folds(zeta, gamma, F, 0.5, 2.5)
    assert len(exact) == 2
    # fold = vertex of a parabola through 3 continuation points spaced ≤ 0.005 in Ω: error ≪ 1e-3
    assert np.allclose(sorted(f["omega"] for f in br.folds), exact, atol=1e-3)


def test_duffing_stability_changes_exactly_at_the_folds():
    hb = HarmonicBalance(duffing(), 5)
    br = continue_frc(hb, 0.5, 2.5, settings=ContinuationSettings(max_domega=0.005))
    change = np.flatnonzero(np.diff(br.stable.astype(int))) + 1
    assert len(br.folds) == 2 and len(change) == 2
    for f, c in zip(sorted(br.folds, key=lambda f: f["index"]), change):
        assert abs(f["index"] - c) <= 1  # a real multiplier crosses +1 where dΩ/ds changes sign
    # middle branch (between the folds along the curve) unstable, the rest stable
    i0, i1 = change
    assert not br.stable[i0:i1].any() and br.stable[:i0].all() and br.stable[i1:].all()


def test_no_impact_sdof_equals_linear_frf_exactly():
    zeta, fm, fa = 0.05, 2.0, 0.05  # |dynamic part| ≤ fa/(2ζ) = 0.5 < fm: teeth never separate
    hb = HarmonicBalance(SdofPairParameters(zeta=zeta, f_mean=fm, f_alt=fa).system(), 7)
    br = continue_frc(hb, 0.3, 2.0, measure="half-pp")
    H = fa / np.abs(1 - br.omega ** 2 + 2j * zeta * br.omega)
    harm = np.array([hb.harmonic_amplitudes(x)[0] for x in br.X])
    # corrector tolerance 1e-9 (relative to F) times the resonant amplification 1/(2ζ) = 10
    assert np.max(np.abs(harm[:, 1] - H)) < 1e-7
    assert np.max(np.abs(harm[:, 2:])) < 1e-7  # linear: no higher harmonics
    assert np.max(np.abs(harm[:, 0] - (1.0 + fm))) < 1e-7  # mean = backlash + static deflection
    assert br.stable.all() and not br.folds


def test_no_impact_pair_equals_linear_frf_exactly():
    p = HerringbonePairParameters(f1=20.0, eps=())  # heavy load, constant stiffness: permanent contact
    s = p.system()
    hb = HarmonicBalance(s, 5)
    M, C, K, W = s.M, s.C, s.K, s.W
    for om in (0.4, 0.97, 1.6):
        X, info = hb.solve(om)
        assert info["converged"]
        harm = hb.harmonic_amplitudes(X)
        for l in (1, 2, 3):
            El = -1j * np.array(p.te)[l - 1] * np.ones(2)  # e = Σ e_l sin lτ = Re(−i e_l e^{ilτ})
            Fl = np.array([2, 0, 0, -2.0]) * p.f_ext[l - 1]
            Z = -(l * om) ** 2 * M + 1j * l * om * C + K + W @ W.T
            rhs = Fl + W @ ((1.0 + 1j * l * om * s.c_mesh) * El)
            xl = np.linalg.solve(Z, rhs)
            dl = np.abs(W.T @ xl - El)
            assert np.allclose(harm[:, l], dl, atol=1e-10)
        assert np.max(np.abs(harm[:, 4:])) < 1e-10


def test_floquet_multipliers_of_linear_oscillator_are_exp_of_eigenvalues():
    zeta = 0.05
    hb = HarmonicBalance(SdofPairParameters(zeta=zeta, f_mean=2.0, f_alt=0.05).system(), 3)
    fa = FloquetAnalyzer(hb)
    for om in (0.3, 1.0, 2.0):
        X, _ = hb.solve(om)
        mu = fa.multipliers(X, om)
        lam = -zeta + 1j * np.sqrt(1 - zeta ** 2)
        exact = np.exp(np.array([lam, lam.conjugate()]) * 2 * np.pi / om)
        assert np.allclose(np.sort_complex(mu), np.sort_complex(exact), atol=1e-9)
        assert classify(mu)["stable"]


def test_symmetric_pair_reduces_to_the_single_mesh_model():
    p = HerringbonePairParameters(load_path="symmetric")
    q = SdofPairParameters(zeta=p.xi, f_mean=p.f1, f_alt=p.f_ext[0], force_cos=p.f_ext[1:],
                           stiffness_cos=p.eps, te_sin=p.te)
    hp = HarmonicBalance(p.system(), 7)
    hq = HarmonicBalance(q.system(), 7)
    for om in (0.5, 0.85, 1.3):
        Xp, ip = hp.solve(om)
        Xq, iq = hq.solve(om)
        assert ip["converged"] and iq["converged"]
        dp = hp.mesh_deflection_coefficients(Xp)
        dq = hq.mesh_deflection_coefficients(Xq)
        assert np.allclose(dp[0], dq[0], atol=1e-8) and np.allclose(dp[1], dq[0], atol=1e-8)


@pytest.mark.parametrize("kwargs, field", [({"xi": -0.1}, "xi"), ({"eps": (0.6, 0.5)}, "eps"),
                                           ({"wear": -1.0}, "wear"), ({"load_path": "x"}, "load_path")])
def test_invalid_pair_parameters_raise_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        HerringbonePairParameters(**kwargs)


def test_omega_step_limit_holds_for_the_corrector_near_a_fold():
    # backlash oscillator x'' + 0.1 x' + f(x) = 0.1 + 0.02 cos Ωt (dead zone ±1): near the softening fold the
    # corrector used to move Ω by up to ds_max = 0.3 and skip the top of the upper branch (a1 = 0.2375 at
    # Ω 0.809 by default against 0.2395 at 0.802 with ds_max = 0.02, which an independent solve_ivp sweep
    # confirms). Every accepted step now obeys the Ω cap, and the default finds the same top as small steps.
    hb = HarmonicBalance(SdofPairParameters(zeta=0.05, f_mean=0.1, f_alt=0.02, backlash=1.0).system(), 11)
    st = ContinuationSettings()
    br = continue_frc(hb, 0.3, 1.2, settings=st, stability=False)
    assert np.max(np.abs(np.diff(br.omega))) <= 1.5 * st.max_domega + 1e-12
    fine = continue_frc(hb, 0.3, 1.2, settings=ContinuationSettings(ds_max=0.02), stability=False)

    def top(b):
        a1 = np.array([hb.harmonic_amplitudes(x)[0][1] for x in b.X])
        i = int(np.argmax(a1))
        return a1[i], b.omega[i]
    (a_def, om_def), (a_fine, om_fine) = top(br), top(fine)
    assert abs(a_def - a_fine) < 2e-3 * a_fine and abs(om_def - om_fine) < 3e-3
    assert abs(om_fine - 0.802) < 3e-3 and abs(a_fine - 0.2395) < 1e-3      # the values the issue states
