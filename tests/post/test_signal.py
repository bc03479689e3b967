"""Spectral analysis on synthetic signals with known lines, amplitudes and phases (gearbox_mbs.post.signal)."""

import numpy as np
import pytest

from gearbox_mbs.post import signal as sig
from gearbox_mbs.errors import ParameterError

FS = 5000.0          # [Hz] sampling rate
N = 10000            # 2 s record → bin spacing 0.5 Hz
T = np.arange(N) / FS
DF = FS / N

# the seed-002/003 gear pair: z1 = 25, z2 = 32; at 600 rpm of the pinion: f1 = 10 Hz, GMF = 250 Hz
Z1, Z2 = 25, 32
F1 = 600.0 / 60.0
F2 = F1 * Z1 / Z2    # 7.8125 Hz
GMF = Z1 * F1


def tone(a, f, ph=0.0, t=T):
    return a * np.cos(2 * np.pi * f * t + ph)


# ------------------------------------------------------------------------------------------- amplitude
@pytest.mark.parametrize("window", ["hann", "flattop", "boxcar", "blackmanharris"])
def test_on_bin_sine_reads_its_amplitude_and_phase(window):
    # on a bin the window's transform vanishes at the image (2f) and the coherent gain Σw/N is divided out:
    # an identity up to round-off, hence 1e-9 relative
    x = tone(3.0, 250.0, 0.7)
    s = sig.amplitude_spectrum(x, FS, window)
    k = int(250.0 / DF)
    assert s.frequency_hz[k] == pytest.approx(250.0)
    assert s.amplitude[k] == pytest.approx(3.0, rel=1e-9)
    assert np.argmax(s.amplitude) == k


def test_hann_half_bin_scalloping_is_the_analytic_loss():
    # Hann between bins reads A·|W(½)| = A·(2/π)/(1−¼) = 0.8488 A (−1.42 dB); finite N changes it by O(1/N²)
    x = tone(2.0, 250.25)
    s = sig.amplitude_spectrum(x, FS, "hann")
    assert s.amplitude.max() == pytest.approx(2.0 * (2 / np.pi) / 0.75, rel=1e-4)


def test_flattop_bin_reading_is_amplitude_correct_between_bins():
    # flat-top windows exist for this: scalloping below 0.02 dB at any offset (scipy's flattop: ≈0.01 dB)
    for d in np.linspace(0.0, 0.5, 6):
        s = sig.amplitude_spectrum(tone(1.5, 300.0 + d * DF), FS, "flattop")
        assert abs(20 * np.log10(s.amplitude.max() / 1.5)) < 0.02


@pytest.mark.parametrize("window", ["hann", "flattop", "blackmanharris"])
@pytest.mark.parametrize("offset_bins", [0.0, 0.13, 0.37, 0.5, 0.74])
def test_refined_peak_is_exact_between_bins(window, offset_bins):
    # the offset is solved from the actual window transform, exact for one tone; what is left is the leakage
    # of the negative-frequency image 1000 bins away (< 1e-6 for these windows) → 1e-5 relative. The flat
    # top's flat main lobe makes the bin ratio insensitive to the offset and amplifies that leakage ×10 in
    # frequency → 1e-4 bin there
    f0 = 251.0 + offset_bins * DF
    x = tone(3.0, f0, -1.1)
    s = sig.amplitude_spectrum(x, FS, window)
    (p,) = sig.find_peaks(s, n_peaks=1)
    assert p.frequency_hz == pytest.approx(f0, abs=(1e-4 if window == "flattop" else 1e-5) * DF)
    assert p.amplitude == pytest.approx(3.0, rel=1e-5)
    # the window's phase runs π rad per bin of offset, so a frequency error δ bins costs ≈ π·δ rad
    assert p.phase_rad == pytest.approx(-1.1, abs=(5e-4 if window == "flattop" else 1e-4))


def test_dc_and_mean_removal():
    x = 5.0 + tone(1.0, 100.0)
    assert sig.amplitude_spectrum(x, FS).amplitude[0] == pytest.approx(0.0, abs=1e-9)   # detrended
    raw = sig.amplitude_spectrum(x, FS, detrend=None)
    assert raw.amplitude[0] == pytest.approx(5.0, rel=1e-9)                              # DC reads the mean


# ----------------------------------------------------------------------------------------------- Welch
def test_welch_parseval_white_noise_variance_and_level():
    rng = np.random.default_rng(1)
    sigma = 2.0
    x = rng.normal(0.0, sigma, 2 ** 17)
    f, p = sig.welch_psd(x, FS, nperseg=4096)
    df = f[1] - f[0]
    # Parseval per segment: Σ PSD·Δf = mean over segments of Σ(w·x)²/Σw² — exact up to round-off
    w = np.hanning(4097)[:-1]
    segs = [x[i:i + 4096] - x[i:i + 4096].mean() for i in range(0, x.size - 4096 + 1, 2048)]
    direct = np.mean([np.sum((w * s_) ** 2) / np.sum(w ** 2) for s_ in segs])
    assert np.sum(p) * df == pytest.approx(direct, rel=1e-9)
    # … ≈ the variance: ~63 overlapping segments of 4096 samples leave a statistical error of ≈0.5 %; 3 %
    assert np.sum(p) * df == pytest.approx(sigma ** 2, rel=0.03)
    # one-sided white-noise level σ²/(fs/2)
    assert np.mean(p[10:-10]) == pytest.approx(sigma ** 2 / (FS / 2), rel=0.03)


def test_welch_integral_of_a_sine_is_its_mean_square():
    # a sine on a segment bin: ∫PSD df = A²/2 exactly (Hann² has no content 2f away)
    x = tone(3.0, 250.0)
    f, p = sig.welch_psd(x, FS, nperseg=1000)
    assert np.sum(p) * (f[1] - f[0]) == pytest.approx(4.5, rel=1e-9)


def test_welch_amplitude_spectrum_reads_a_sine_between_bins_and_averages_the_noise():
    # a stationary sine between bins of the 0.2 s segments reads its amplitude once refined (the bin ratios of
    # every segment are those of one tone: identity); white noise σ reads E[A_k²] = 4σ²Σw²/(Σw)² per bin
    # (E|X_k|² = σ²Σw²), and averaging K segments of Hann at 50 % overlap cuts the relative scatter of A_k² to
    # √((1 + 2ρ²)/K), ρ = 1/6 the Hann correlation at half-overlap (Welch 1967) — independent references
    rng = np.random.default_rng(4)
    sigma = 0.5
    x = rng.normal(0.0, sigma, 2 ** 17) + tone(2.0, 251.3, 0.7, np.arange(2 ** 17) / FS)
    spec, k = sig.welch_amplitude_spectrum(x, FS, nperseg=1000, overlap=0.5)
    assert k == (2 ** 17 - 1000) // 500 + 1 and spec.df_hz == pytest.approx(5.0)
    p = spec.amplitude_at(251.3)
    assert p.frequency_hz == pytest.approx(251.3, abs=0.02) and p.amplitude == pytest.approx(2.0, rel=2e-3)
    w = np.hanning(1001)[:-1]
    noise = spec.amplitude[(spec.frequency_hz > 600) & (spec.frequency_hz < 2400)] ** 2
    assert np.mean(noise) == pytest.approx(4 * sigma ** 2 * np.sum(w ** 2) / np.sum(w) ** 2, rel=0.02)
    cv = np.sqrt((1 + 2 / 36) / k)
    assert np.std(noise) / np.mean(noise) == pytest.approx(cv, rel=0.1)
    with pytest.raises(ParameterError, match="overlap"):
        sig.welch_amplitude_spectrum(x, FS, nperseg=1000, overlap=1.0)


# ----------------------------------------------------------------------------------------- steady state
def test_steady_window_and_whole_periods():
    x = np.arange(N, dtype=float)
    y = sig.steady_window(x, FS, 0.2, t0_s=0.1)       # keep t ≥ 0.2 s with samples at 0.1 + n/fs
    assert y[0] == pytest.approx(0.1 * FS)
    y = sig.steady_window(x, FS, 0.0, period_s=1 / F2)  # whole revolutions of the gear: 15 × 640 samples
    assert y.size == 15 * 640
    with pytest.raises(ParameterError, match="t_start_s"):
        sig.steady_window(x, FS, 5.0)


def test_lines_on_bins_after_trimming_to_whole_revolutions():
    # 2 s of a 7.8125 Hz shaft is 15.625 turns; trimmed to 15 turns every shaft/sideband line is on a bin
    x = tone(1.0, GMF) + tone(0.2, GMF + F2) + tone(0.1, F2)
    y = sig.steady_window(x, FS, 0.0, period_s=1 / F2)
    s = sig.amplitude_spectrum(y, FS, "hann")
    for f, a in ((GMF, 1.0), (GMF + F2, 0.2), (F2, 0.1)):
        k = int(round(f / s.df_hz))
        assert s.frequency_hz[k] == pytest.approx(f, abs=1e-9)
        assert s.amplitude[k] == pytest.approx(a, rel=1e-6)


# ------------------------------------------------------------------------------------------------ labels
def gear_signal(rng=None):
    x = (tone(1.0, GMF, 0.3) + tone(0.3, 2 * GMF, 1.0) + tone(0.12, GMF + F2) + tone(0.1, GMF - F2, 2.0)
         + tone(0.05, GMF - 2 * F1) + tone(0.2, F1) + tone(0.08, 2 * F2) + tone(0.15, 26.91))
    if rng is not None:
        x = x + rng.normal(0.0, 0.01, x.size)
    return x


def test_labels_of_a_synthetic_gear_signal():
    x = gear_signal(np.random.default_rng(3))
    s = sig.amplitude_spectrum(x, FS, "hann")
    peaks = sig.label_peaks(sig.find_peaks(s, threshold_db=40), GMF, {"f1": F1, "f2": F2}, df_hz=s.df_hz)
    got = {p.label: p for p in peaks}
    expected = {"1xGMF": 1.0, "2xGMF": 0.3, "1xGMF+1xf2": 0.12, "1xGMF-1xf2": 0.1, "1xGMF-2xf1": 0.05,
                "1xf1": 0.2, "2xf2": 0.08}
    assert set(expected) <= set(got)
    for lab, a in expected.items():
        # noise σ = 0.01 spread over a Hann line (ENBW 1.5 bins of 0.5 Hz) adds ≈ 1e-4 to an amplitude
        assert got[lab].amplitude == pytest.approx(a, abs=2e-3)
    unexplained = [p for p in peaks if p.label is None]
    assert [round(p.frequency_hz, 2) for p in unexplained] == [26.91]   # the seed's "contact-ratio" line


def test_label_priority_and_tolerance():
    lines = sig.gear_lines(GMF, {"f1": F1, "f2": F2}, n_shaft_harmonics=30)
    # 25×f1 coincides with 1×GMF (z1 = 25): the simpler explanation wins
    assert sig.label_frequency(GMF + 0.01, lines, 0.1) == "1xGMF"
    assert sig.label_frequency(GMF - 2 * F2, lines, 0.1) == "1xGMF-2xf2"
    assert sig.label_frequency(3 * F1, lines, 0.1) == "3xf1"
    assert sig.label_frequency(GMF + 3.9, lines, 0.1) is None      # between sidebands


# ------------------------------------------------------------------------------------------------- phase
def test_phase_at_off_bin_frequency():
    a, ph = sig.phase_at(tone(0.7, 7.3, 0.4) + tone(1.0, GMF), FS, 7.3)
    # image of 7.3 Hz removed analytically; the 250 Hz line is 485 bins away (Hann leakage < 1e-8)
    assert a == pytest.approx(0.7, rel=1e-4)
    assert ph == pytest.approx(0.4, abs=1e-4)


def test_phase_on_the_absolute_time_axis():
    # samples start at t0 = 0.37 s: the phase is that of cos(2πf t + φ) with t absolute
    t0 = 0.37
    _, ph = sig.phase_at(tone(1.0, 7.3, 0.4, t=t0 + T), FS, 7.3, t0_s=t0)
    assert ph == pytest.approx(0.4, abs=1e-4)


def test_left_right_phase_opposition_and_offset():
    rng = np.random.default_rng(5)
    common = tone(1.0, GMF)
    left = common + tone(0.3, F2, 0.2) + rng.normal(0, 0.02, N)
    right = common + tone(0.25, F2, 0.2 + np.pi) + rng.normal(0, 0.02, N)
    # noise 0.02 over 2 s → phase noise ≈ 0.02/0.25/√(N/1.5) ≈ 1e-3 rad; tolerance 0.01 rad
    assert abs(sig.cross_phase(left, right, FS, F2)) == pytest.approx(np.pi, abs=0.01)
    y = common + tone(0.3, F2, 0.2 + 0.9)
    assert sig.cross_phase(left, y, FS, F2) == pytest.approx(0.9, abs=0.01)
    # at the mesh frequency the two halves are in phase
    assert sig.cross_phase(left, right, FS, GMF) == pytest.approx(0.0, abs=0.01)


# ---------------------------------------------------------------------------------------- orders, run-up
def test_order_axis():
    s = sig.amplitude_spectrum(tone(1.0, GMF), FS)
    o = s.orders(F1)
    assert o[np.argmax(s.amplitude)] == pytest.approx(Z1)   # the mesh is order z1 of its shaft
    assert sig.order_axis([F2], F2)[0] == pytest.approx(1.0)


def test_waterfall_stationary_and_run_up_order_track():
    fs = 2000.0
    t = np.arange(int(10 * fs)) / fs
    speed = 5.0 + 0.1 * t                        # shaft 5 → 6 Hz in 10 s
    phase = 2 * np.pi * (5.0 * t + 0.05 * t ** 2)  # ∫ speed dt
    x = 0.8 * np.cos(Z1 * phase) + 0.2 * np.cos(phase)
    wf = sig.waterfall(x, fs, segment_s=0.5, overlap=0.5, speed_hz=speed)
    assert wf.amplitude.shape == (wf.time_s.size, wf.frequency_hz.size)
    assert wf.shaft_hz[0] == pytest.approx(5.0 + 0.1 * wf.time_s[0], rel=1e-6)   # linear speed: mean = centre
    sh, a25 = sig.order_track(wf, Z1)
    _, a1 = sig.order_track(wf, 1.0)
    # order 25 sweeps 2.5 Hz/s → 1.25 Hz (0.6 bin) per 0.5 s slice; the smearing of a Hann-windowed chirp
    # of 0.6 bin costs < 0.5 %; 1 % tolerance
    assert np.allclose(a25, 0.8, rtol=0.01)
    assert np.allclose(a1, 0.2, rtol=0.01)
    fig = wf.figure(orders=True)
    assert len(fig.axes) == 2
    # the same shaft turning the other way (a negative speed channel, e.g. speed.output): the orders of a
    # line do not depend on the sense of rotation (was: negative orders, an empty order map)
    wf_neg = sig.waterfall(x, fs, segment_s=0.5, overlap=0.5, speed_hz=-speed)
    assert np.allclose(wf_neg.shaft_hz, wf.shaft_hz, rtol=1e-12)
    assert np.allclose(sig.order_track(wf_neg, Z1)[1], a25, rtol=1e-12)
    assert len(wf_neg.figure(orders=True).axes) == 2
    with pytest.raises(ParameterError, match="speed_hz"):     # standstill: no order axis
        sig.waterfall(x, fs, segment_s=0.5, speed_hz=np.zeros_like(x))


def test_bad_inputs_raise_named_errors():
    with pytest.raises(ParameterError, match="fs_hz"):
        sig.amplitude_spectrum(np.ones(100), -1.0)
    with pytest.raises(ParameterError, match="window"):
        sig.amplitude_spectrum(np.ones(100), FS, "no-such-window")
    with pytest.raises(ParameterError, match="x"):
        sig.amplitude_spectrum(np.ones((10, 10)), FS)
    with pytest.raises(ParameterError, match="order"):
        sig.order_track(sig.waterfall(np.ones(1000), FS, segment_s=0.02), 25)


def test_line_component_whole_periods_and_trend():
    """A cos(2πft + φ) on a linear ramp: the whole-period DFT with trend removal returns A e^{iφ}."""
    fs, f = 4000.0, 37.5
    t = np.arange(0, 0.9, 1 / fs)
    x = 3.0 + 40.0 * t + 2.5 * np.cos(2 * np.pi * f * t + 0.7) + 0.4 * np.cos(2 * np.pi * 3 * f * t)
    z = sig.line_component(t, x, f, t_start_s=0.1)
    assert abs(z) == pytest.approx(2.5, rel=2e-3)  # residual trend leakage of a non-periodic ramp: < 0.2 %
    assert np.angle(z) == pytest.approx(0.7, abs=2e-3)
    with pytest.raises(ValueError, match="whole period"):
        sig.line_component(t, x, 0.5, t_start_s=0.1)


# ------------------------------------------------------------------------------- least-squares line fit
# the perfect-gear window of the seed-002 runs: 0.3 … 0.998 s at 10 kHz (0.698 s = 5.45 turns of the 7.8125 Hz
# gear, 174.5 mesh periods: no common period of the lines)
FS_SIM = 10000.0
T_SIM = 0.3 + np.arange(int(round(0.698 * FS_SIM))) / FS_SIM


def whole_period_dft(t, x, f):
    """The single-line estimator this module used to have: a rectangular DFT over the whole periods of f that
    fit, linear trend removed (kept here as the reference whose bias the line fit removes)."""
    n = int(np.floor((t[-1] - t[0]) * f + 1e-6))
    keep = t <= t[0] + n / f - 0.5 * (t[1] - t[0])
    tt, xx = t[keep], x[keep]
    xx = xx - np.polyval(np.polyfit(tt, xx, 1), tt)
    return complex(2.0 * np.mean(xx * np.exp(-2j * np.pi * f * tt))), tt[-1] - tt[0] + (tt[1] - tt[0])


def test_line_fit_of_gear_lines_in_a_window_that_is_no_common_period():
    # reference independent of the code: the synthetic amplitudes and phases. The model holds every line in
    # the record, so the fit is exact up to round-off (1e-9 relative; the acceptance band asked for is 0.5 %)
    lines = {GMF: (6850.0, 0.3), GMF - F2: (400.0, 1.1), GMF + F2: (250.0, -2.0), 2 * GMF: (1500.0, 0.5)}
    x = 12000.0 + 800.0 * T_SIM + sum(a * np.cos(2 * np.pi * f * T_SIM + p) for f, (a, p) in lines.items())
    fit = sig.fit_lines(T_SIM, x, list(lines))
    for i, (a, p) in enumerate(lines.values()):
        assert fit.amplitude[i] == pytest.approx(a, rel=1e-9)
        assert fit.phase_rad[i] == pytest.approx(p, abs=1e-9)       # absolute time axis (first sample 0.3 s)
    assert fit.mean == pytest.approx(12000.0 + 800.0 * T_SIM.mean(), rel=1e-9)
    assert fit.resolved.all() and fit.notes == ()
    # the same through the gear-line table (GMF harmonics, ±3 sidebands of f1 and f2, shaft harmonics)
    g = sig.fit_gear_lines(T_SIM, x, GMF, {"f1": F1, "f2": F2}, fmax_hz=3 * GMF)
    for lab, f in (("1xGMF", GMF), ("1xGMF-1xf2", GMF - F2), ("1xGMF+1xf2", GMF + F2), ("2xGMF", 2 * GMF)):
        assert g.amplitude_of(lab) == pytest.approx(lines[f][0], rel=1e-9)
    assert g.amplitude_of("1xGMF+2xf1") == pytest.approx(0.0, abs=1e-6)     # absent lines read zero


def test_whole_period_dft_leaks_the_gmf_into_its_sidebands_and_the_line_fit_does_not():
    # a pure 6850 N mesh line. The whole-period DFT at 250 ∓ 7.8125 Hz reads the line's leakage: the
    # rectangular window of length T_n (whole periods of the *requested* line) has the transform
    # (A/2)|sinc((f0 − f) T_n)| (+ its image, ≈ 1e-3 of it here): ≈ 5.7 % of 6850 N (independent reference:
    # the analytic kernel). The line fit of the record reads 0 there.
    x = 6850.0 * np.cos(2 * np.pi * GMF * T_SIM + 0.3)
    for f in (GMF - F2, GMF + F2):
        z, t_n = whole_period_dft(T_SIM, x, f)
        kernel = 6850.0 * abs(np.sinc((GMF - f) * t_n))
        assert abs(z) == pytest.approx(kernel, rel=0.02)        # the image and the sampled kernel: < 2 %
        assert abs(z) > 350.0                                    # the bias the study tables carried
        assert abs(sig.line_component(T_SIM, x, f, 0.3)) < 1e-6   # lines found in the record itself
        assert abs(sig.line_component(T_SIM, x, f, 0.3, lines=[GMF])) < 1e-6


def test_line_fit_under_noise_is_unbiased_and_its_standard_error_is_right():
    # white noise σ on four lines; over 60 records the mean error is within 4 standard errors of the mean
    # (a bias test that fails for the leakage above) and the reported standard error agrees with the scatter
    # to 25 % (the scatter of 60 samples is itself known to ±9 %; the white-noise covariance is exact)
    rng = np.random.default_rng(11)
    lines = {GMF: 1.0, GMF - F2: 0.1, GMF + F2: 0.12, 2 * GMF: 0.3}
    x0 = sum(a * np.cos(2 * np.pi * f * T_SIM + 0.1 * f) for f, a in lines.items())
    sigma = 0.05
    amps, ses, floors = [], [], []
    for _ in range(60):
        fit = sig.fit_lines(T_SIM, x0 + rng.normal(0.0, sigma, T_SIM.size), list(lines))
        amps.append(fit.amplitude)
        ses.append(fit.std_error)
        floors.append(fit.noise_floor)
    amps, ses = np.array(amps), np.array(ses)
    scatter = amps.std(axis=0)
    assert np.all(np.abs(amps.mean(axis=0) - list(lines.values())) < 4 * scatter / np.sqrt(60))
    np.testing.assert_allclose(ses.mean(axis=0), scatter, rtol=0.25)
    # each line within 0.5 % at this noise (σ/A = 5 % per sample on the 1.0 line; standard error ≈ 0.1 %)
    assert np.all(np.abs(amps[:, 0] - 1.0) < 0.005)
    # noise floor: the RMS amplitude a Hann bin of white noise reads, 2σ·sqrt(Σw²)/Σw (analytic)
    n = np.arange(T_SIM.size)
    w = 0.5 - 0.5 * np.cos(2 * np.pi * n / n.size)
    np.testing.assert_allclose(np.mean(floors), 2 * sigma * np.sqrt(np.sum(w ** 2)) / np.sum(w), rtol=0.05)


def test_lines_closer_than_the_resolution_are_flagged_not_guessed():
    df = 1.0 / (T_SIM.size / FS_SIM)
    x = np.cos(2 * np.pi * 100.0 * T_SIM) + 0.5 * np.cos(2 * np.pi * (100.0 + 0.4 * df) * T_SIM)
    fit = sig.fit_lines(T_SIM, x, [100.0, 100.0 + 0.4 * df], labels=["a", "b"])
    assert not fit.resolved.any()
    assert np.isnan(fit.amplitude[1]) and np.isfinite(fit.amplitude[0])   # a holds the pair, b is not guessed
    assert "b (" in fit.notes[0] and "closer than 1/T" in fit.notes[0]
    # the same frequency under two names (25×f1 = 1×GMF for z1 = 25): fitted once, the simpler name kept
    g = sig.fit_gear_lines(T_SIM, np.cos(2 * np.pi * GMF * T_SIM), GMF, {"f1": F1}, fmax_hz=300.0,
                           n_shaft_harmonics=30)
    assert g.amplitude_of("1xGMF") == pytest.approx(1.0, rel=1e-9)
    assert np.isnan(g.amplitude_of("25xf1")) and any("25xf1 is the same frequency as 1xGMF" in s for s in g.notes)
    # a line within a fraction of a bin of 0 Hz cannot be told from the mean/trend
    with pytest.raises(ParameterError, match="whole period"):
        sig.line_component(T_SIM, x, 0.5 / (T_SIM[-1] - T_SIM[0]), 0.3)
    with pytest.raises(ParameterError, match="closer than"):
        sig.line_component(T_SIM, x, 100.0, 0.3, lines=[100.0 + 0.4 * df])


def test_an_unexplained_mode_beside_a_gear_line_is_fitted_too_when_asked():
    # a 41.27 Hz mode (3000 N) 1.27 Hz (2.5 bins of a 2 s window) from 4×f1 = 40 Hz (5 N): left out of the
    # model it leaks into 4×f1 through the Hann main lobe; found in the residual and fitted with the gear lines,
    # 4×f1 reads its 5 N (reference: the synthetic amplitudes). The mode's frequency is the residual peak's,
    # refined between bins with 4×f1 still beside it: good to ~1e-4 bin, which leaves ≈ 0.1 % on the 5 N line
    # 600× smaller; 0.5 % is the acceptance band
    t = np.arange(int(2.0 * FS_SIM)) / FS_SIM
    x = 6850.0 * np.cos(2 * np.pi * GMF * t) + 5.0 * np.cos(2 * np.pi * 4 * F1 * t) \
        + 3000.0 * np.cos(2 * np.pi * 41.27 * t + 0.4)
    plain = sig.fit_gear_lines(t, x, GMF, {"f1": F1, "f2": F2}, fmax_hz=300.0)
    assert abs(plain.amplitude_of("4xf1") - 5.0) > 50.0
    fit = sig.fit_gear_lines(t, x, GMF, {"f1": F1, "f2": F2}, fmax_hz=300.0, other_lines=3)
    assert fit.amplitude_of("4xf1") == pytest.approx(5.0, rel=5e-3)
    assert fit.amplitude_of("41.27Hz") == pytest.approx(3000.0, rel=1e-4)
