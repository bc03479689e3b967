"""Speed from the data and the gear-line table on synthetic field recordings with known truth: a rig whose
running speed is off its nominal one (0.01–1 %), noise, sidebands, amplitude and frequency modulation, a slow
drift within the record (gearbox_mbs.post.signal.estimate_speed / fit_gear_lines). References are the synthetic
speeds and amplitudes, and Bessel functions for frequency modulation (independent of the code)."""

import numpy as np
import pytest
import scipy.special

from gearbox_mbs.post import signal as sig

FS = 25600.0          # [Hz] a common DAQ rate
Z = 23                # pinion teeth
RPM = 2000.0          # nominal pinion speed [rpm]
F1 = RPM / 60.0
GMF = Z * F1          # 766.67 Hz nominal


def record(ratio, lines, t_end=2.0, noise=1e-3, seed=0):
    """Σ A cos(2π·ratio·f t + φ) for {(k, m): A} meaning the line k·GMF + m·f1 (k = 0: shaft harmonic)."""
    t = np.arange(int(FS * t_end)) / FS
    x = np.random.default_rng(seed).normal(0.0, noise, t.size)
    for (k, m), a in lines.items():
        f = ratio * (k * GMF + m * F1)
        x += a * np.cos(2 * np.pi * f * t + 0.37 * (k + 1) + 0.11 * m)
    return t, x


LINES = {(1, 0): 1.0, (2, 0): 0.4, (3, 0): 0.15, (1, -1): 0.1, (1, 1): 0.08, (2, -2): 0.05, (0, 1): 0.2,
         (0, 2): 0.06}


def label(k, m):
    if k == 0:
        return f"{m}xf1"
    return f"{k}xGMF" + ("" if m == 0 else f"{'+' if m > 0 else '-'}{abs(m)}xf1")


@pytest.mark.parametrize("offset", [1e-4, -8e-5, 1e-3, 1e-2, -1e-2])
def test_speed_off_nominal_is_found_to_0_005_percent_and_every_line_to_0_5_percent(offset):
    ratio = 1.0 + offset
    t, x = record(ratio, LINES, seed=int(1e6 * abs(offset)))
    est = sig.estimate_speed(t, x, GMF, {"f1": F1})
    assert est.found and not est.notes
    # the acceptance band is 0.005 %; with noise 1e-3 on a unit line over 2 s the least-squares estimate is good
    # to ~1e-6 relative, and its stated standard error is that size (checked by Monte Carlo below)
    assert est.ratio == pytest.approx(ratio, rel=5e-5)
    assert abs(est.ratio - ratio) < 6 * est.ratio_std
    fit = sig.fit_gear_lines(t, x, est.mesh_frequency_hz, est.shaft_frequencies_hz, fmax_hz=4 * GMF)
    for (k, m), a in LINES.items():
        assert fit.amplitude_of(label(k, m)) == pytest.approx(a, rel=5e-3)
    # at the nominal speed instead, 1 % off moves 1×GMF by 7.7 Hz = 15 bins: the line is lost
    if abs(offset) >= 1e-2:
        nominal = sig.fit_gear_lines(t, x, GMF, {"f1": F1}, fmax_hz=4 * GMF)
        assert nominal.amplitude_of("1xGMF") < 0.1


@pytest.mark.slow      # ≈ 9 s under load: outside the default suite's budget, run in CI's selection
def test_speed_standard_error_agrees_with_the_scatter():
    # 30 noise records: the reported standard error within 35 % of the scatter (the scatter of 30 samples is
    # known to ±13 %; the linearised error model is the rest)
    rng_ratio = 1.0037
    errs, sds = [], []
    for seed in range(30):
        t, x = record(rng_ratio, LINES, t_end=1.0, noise=0.5, seed=seed)
        est = sig.estimate_speed(t, x, GMF, {"f1": F1})
        errs.append(est.ratio - rng_ratio)
        sds.append(est.ratio_std)
    assert np.mean(sds) == pytest.approx(np.std(errs), rel=0.35)
    assert abs(np.mean(errs)) < 4 * np.std(errs) / np.sqrt(30)          # unbiased


def test_amplitude_modulation_sidebands():
    # A(1 + μ cos 2πf1 t) cos 2π GMF t = carrier A and sidebands μA/2 at GMF ± f1 (identity)
    ratio = 1.0 - 8e-5
    t = np.arange(int(FS * 2.0)) / FS
    f1, g = ratio * F1, ratio * GMF
    mu = 0.3
    x = (1 + mu * np.cos(2 * np.pi * f1 * t)) * np.cos(2 * np.pi * g * t) \
        + np.random.default_rng(4).normal(0, 1e-3, t.size)
    est = sig.estimate_speed(t, x, GMF, {"f1": F1})
    assert est.ratio == pytest.approx(ratio, rel=5e-5)
    fit = sig.fit_gear_lines(t, x, est.mesh_frequency_hz, est.shaft_frequencies_hz, fmax_hz=2 * GMF)
    assert fit.amplitude_of("1xGMF") == pytest.approx(1.0, rel=5e-3)
    for lab in ("1xGMF-1xf1", "1xGMF+1xf1"):
        assert fit.amplitude_of(lab) == pytest.approx(mu / 2, rel=5e-3)


def test_frequency_modulation_sidebands_are_bessel_functions():
    # cos(2π GMF t + β sin 2πf1 t) = Σ_n J_n(β) cos(2π(GMF + n f1) t): |line n| = |J_n(β)| (Jacobi–Anger)
    ratio = 1.0 + 2e-3
    t = np.arange(int(FS * 2.0)) / FS
    f1, g = ratio * F1, ratio * GMF
    beta = 0.8
    x = np.cos(2 * np.pi * g * t + beta * np.sin(2 * np.pi * f1 * t)) \
        + np.random.default_rng(5).normal(0, 1e-4, t.size)
    est = sig.estimate_speed(t, x, GMF, {"f1": F1})
    assert est.ratio == pytest.approx(ratio, rel=5e-5)
    fit = sig.fit_gear_lines(t, x, est.mesh_frequency_hz, est.shaft_frequencies_hz, fmax_hz=1.5 * GMF,
                             n_sidebands=5)
    for n in range(-3, 4):
        lab = "1xGMF" if n == 0 else f"1xGMF{'+' if n > 0 else '-'}{abs(n)}xf1"
        assert fit.amplitude_of(lab) == pytest.approx(abs(scipy.special.jv(n, beta)), rel=5e-3)


def test_a_slow_speed_drift_within_the_record_is_reported():
    # the speed rises linearly by 0.02 % over 4 s: the mean speed is found to 0.005 %, and the halves differ by
    # half the rise (their means are ¼ and ¾ of the way: 0.01 %), far beyond their uncertainty → a notice
    t = np.arange(int(FS * 4.0)) / FS
    rise = 2e-4
    r = 1.0 + 5e-4 + rise * (t / t[-1] - 0.5)
    phase = 2 * np.pi * np.cumsum(r) / FS                     # ∫ ratio dt (per unit frequency)
    x = np.cos(GMF * phase) + 0.4 * np.cos(2 * GMF * phase) + 0.2 * np.cos(F1 * phase) \
        + np.random.default_rng(6).normal(0, 1e-3, t.size)
    est = sig.estimate_speed(t, x, GMF, {"f1": F1})
    assert est.ratio == pytest.approx(1.0 + 5e-4, rel=5e-5)
    assert est.drift == pytest.approx(rise / 2, rel=0.2)
    assert any("differs by" in n for n in est.notes)


def test_no_gear_line_keeps_the_nominal_speed():
    t = np.arange(int(FS)) / FS
    est = sig.estimate_speed(t, np.random.default_rng(7).normal(0, 1.0, t.size), GMF, {"f1": F1})
    assert not est.found and est.ratio == 1.0 and "nominal speed is kept" in est.notes[0]
