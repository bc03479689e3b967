"""The order domain on synthetic run-ups with known orders and amplitudes (gearbox_mbs.post.signal): angular
resampling from a speed channel or a tacho, order spectrum, time-synchronous average, the condition indicators
FM0, FM4, NA4, SER against their closed forms, and the envelope spectrum of an amplitude modulation."""

import numpy as np
import pytest

from gearbox_mbs.post import signal as sig
from gearbox_mbs.errors import ParameterError

FS = 20000.0
Z = 25


def run_up(t_end=6.0, f_start=8.0, f_end=12.0):
    """A pinion running up linearly from f_start to f_end [Hz]: (t, speed [Hz], shaft angle [rev])."""
    t = np.arange(int(FS * t_end)) / FS
    a = (f_end - f_start) / t_end
    return t, f_start + a * t, f_start * t + 0.5 * a * t ** 2


def test_order_spectrum_of_a_run_up_reads_each_order_to_0_5_percent():
    # mesh order 25 (1.0), 2×mesh (0.3), a sideband at order 24 (0.1) and the shaft order 1 (0.2) while the
    # speed rises by 50 %: in time the lines smear over 100 Hz; at equal angles they are lines again. Reference:
    # the synthetic orders and amplitudes
    t, f, th = run_up()
    x = (np.cos(2 * np.pi * Z * th) + 0.3 * np.cos(2 * np.pi * 2 * Z * th + 1.0)
         + 0.1 * np.cos(2 * np.pi * (Z - 1) * th) + 0.2 * np.cos(2 * np.pi * th + 0.5))
    ang, xa, spr = sig.angular_resample(x, FS, f)
    assert ang[-1] == pytest.approx(th[-1], abs=1.0 / spr)
    spec = sig.order_spectrum(xa, spr)
    assert spec.df_hz == pytest.approx(1.0 / np.floor(th[-1]))          # resolution: 1 / revolutions
    for order, a in ((Z, 1.0), (2 * Z, 0.3), (Z - 1, 0.1), (1, 0.2)):
        # whole revolutions put every integer order on a bin; the cubic-spline interpolation of a line at
        # 2×mesh (≈ 12 samples per period at the end) costs < 0.1 %
        assert spec.amplitude_at(order, search_bins=0).amplitude == pytest.approx(a, rel=5e-3)


def test_speed_from_a_tacho_pulse_train():
    t, f, th = run_up()
    tacho = (np.mod(th, 1.0) < 0.1).astype(float)                     # once per revolution, 10 % duty
    sp = sig.speed_from_tacho(tacho, FS)
    # between pulses the speed is the mean over one revolution: a linear ramp is exact at the mid time,
    # linear interpolation in between; pulse times are good to a fraction of a sample (1/20000 s in ~0.1 s)
    inner = (t > 0.2) & (t < t[-1] - 0.2)
    np.testing.assert_allclose(sp[inner], f[inner], rtol=2e-3)
    x = np.cos(2 * np.pi * Z * th)
    _, xa, spr = sig.angular_resample(x, FS, sp)
    assert sig.order_spectrum(xa[spr:-spr], spr).amplitude_at(Z, search_bins=0).amplitude == pytest.approx(1.0, rel=0.02)
    with pytest.raises(ParameterError, match="pulses"):
        sig.speed_from_tacho(np.zeros(1000), FS)


def test_speed_profile_of_a_run_up_without_tacho_from_its_mesh_line():
    # run-up 8 → 12 Hz in 6 s (linear: the reference speed f(t) = 8 + 2t/3 Hz is analytic, independent), with the
    # mesh order 25, 2×mesh, sidebands 24/26, the shaft order, a line of another shaft at order 25·25/32 and noise
    # σ = 0.02: the 25th-order ridge of the short-time spectra, then phase demodulation, gives the speed at every
    # sample within the 0.005 % (the method reaches 1.3e-5 here, the record's ends included), and the
    # order spectrum resampled on it reads every order within 0.5 % (noise floor on the 0.1 line ≈ 0.15 %)
    t, f, th = run_up()
    lines = {Z: 1.0, 2 * Z: 0.3, Z - 1: 0.1, Z + 1: 0.08, 1: 0.2, Z * 25 / 32: 0.1}
    x = sum(a * np.cos(2 * np.pi * o * th + 0.1 * o) for o, a in lines.items()) \
        + np.random.default_rng(2).normal(0.0, 0.02, t.size)
    sp = sig.estimate_speed_profile(x, FS, Z, (7.0, 13.0), separation_orders=25 / 32)
    assert not sp.notes and sp.line_snr_db > 30
    assert np.max(np.abs(sp.speed_hz / f - 1)) < 5e-5
    assert np.max(np.abs(sp.ridge_speed_hz / np.interp(sp.ridge_time_s, t, f) - 1)) < 1e-3     # first stage
    _, xa, spr = sig.angular_resample(x, FS, sp.speed_hz)
    spec = sig.order_spectrum(xa, spr)
    for order in (Z, 2 * Z, Z - 1, Z + 1, 1):
        assert spec.amplitude_at(order, search_bins=0).amplitude == pytest.approx(lines[order], rel=5e-3)
    # a record without the line: said so, not hidden
    noise = np.random.default_rng(3).normal(0.0, 1.0, t.size)
    assert "unreliable" in sig.estimate_speed_profile(noise, FS, Z, (7.0, 13.0)).notes[0]
    assert "revolutions" in sig.estimate_speed_profile(x[:2000], FS, Z, (7.0, 13.0)).notes[0]     # 0.7 rev
    with pytest.raises(ParameterError, match="speed_range_hz"):
        sig.estimate_speed_profile(x, FS, Z, (7.0, 500.0))


def test_speed_profile_of_an_accelerating_run_up_does_not_lock_on_the_stronger_2x_mesh_line():
    # the speed rises 5 → 7.5 Hz as f(t) = 5 + 2.5 (t/8)² (analytic, independent) but the band given is wide,
    # 4–16 Hz: order 25 × that band holds 2×GMF all the time, and 2×GMF (1.0) is stronger than 1×GMF (0.5) —
    # a ridge of the line alone reads twice the speed (harmonics=1: 100 % off). Scored with its harmonics the
    # ridge stays on order 25: the speed is within 0.01 % at every sample (0.0048 % measured; 0.066 % at the ends
    # without the end windows' direct fit, 0.016 % with it before the ridge's local quadratics were blended), and
    # the orders within 0.5 %
    fs = 10000.0
    t = np.arange(int(fs * 8.0)) / fs
    f = 5.0 + 2.5 * (t / 8.0) ** 2
    th = 5.0 * t + 2.5 * t ** 3 / (3 * 64.0)
    x = 0.5 * np.cos(2 * np.pi * Z * th) + 1.0 * np.cos(2 * np.pi * 2 * Z * th) + 0.1 * np.cos(2 * np.pi * (Z + 1) * th) \
        + np.random.default_rng(0).normal(0.0, 0.05, t.size)
    sp = sig.estimate_speed_profile(x, fs, Z, (4.0, 16.0))
    assert np.max(np.abs(sp.speed_hz / f - 1)) < 1e-4
    _, xa, spr = sig.angular_resample(x, fs, sp.speed_hz)
    spec = sig.order_spectrum(xa, spr)
    for order, a in ((Z, 0.5), (2 * Z, 1.0), (Z + 1, 0.1)):
        assert spec.amplitude_at(order, search_bins=0).amplitude == pytest.approx(a, rel=5e-3)
    one_line = sig.estimate_speed_profile(x, fs, Z, (4.0, 16.0), harmonics=1)
    assert np.median(one_line.speed_hz / f) == pytest.approx(2.0, rel=1e-3)       # what the harmonics prevent


def test_speed_profile_of_a_fluctuating_speed_holds_at_the_record_ends():
    # the speed swings ±10 % every 4 s, f(t) = 10 + sin(2π·0.25 t) Hz (analytic, independent): where the record
    # starts and ends the demodulation's low-pass sees one side only (0.44 % off there); the direct fit of the end
    # windows (a polynomial angle correction with every line above the noise in the model) brings every sample
    # within 0.05 % (0.015 % measured), the inner 90 % within 0.02 % (0.0054 %)
    fs = 20000.0
    t = np.arange(int(fs * 8.0)) / fs
    f = 10.0 + np.sin(2 * np.pi * 0.25 * t)
    th = 10.0 * t + (1 - np.cos(2 * np.pi * 0.25 * t)) / (2 * np.pi * 0.25)
    x = 0.5 * np.cos(2 * np.pi * Z * th) + 1.0 * np.cos(2 * np.pi * 2 * Z * th) + 0.1 * np.cos(2 * np.pi * (Z + 1) * th) \
        + np.random.default_rng(0).normal(0, 0.05, t.size)
    sp = sig.estimate_speed_profile(x, fs, Z, (8.5, 11.5))
    err = np.abs(sp.speed_hz / f - 1)
    inner = (t > 0.4) & (t < 7.6)
    assert err.max() < 5e-4 and err[inner].max() < 2e-4
    assert np.max(np.abs(sp.angle_rev - th)) < 1e-2 / Z    # the angle within 1 % of a tooth (6.3e-5 rev measured)


def test_speed_profile_of_a_noisy_near_constant_speed_keeps_the_ends_of_the_demodulation():
    # a measured record's case: 25 Hz ± 0.2 % (f(t) analytic, independent), lines 1 / 0.3 / 0.1 in noise σ 0.1.
    # Here the end windows' polynomial slope scatters more (0.027 % if applied as fitted) than the demodulation
    # errs: a correction within 3 standard deviations of zero is not applied, so every sample stays within the
    # issue's 0.005 % (0.0032 % measured; 0.0024 % without the end windows)
    fs = 20000.0
    t = np.arange(int(fs * 8.0)) / fs
    f = 25.0 * (1 + 0.002 * np.sin(2 * np.pi * 0.1 * t))
    th = 25.0 * t + 25.0 * 0.002 * (1 - np.cos(2 * np.pi * 0.1 * t)) / (2 * np.pi * 0.1)
    x = np.cos(2 * np.pi * 30 * th) + 0.3 * np.cos(2 * np.pi * 60 * th) + 0.1 * np.cos(2 * np.pi * 31 * th) \
        + np.random.default_rng(0).normal(0, 0.1, t.size)
    sp = sig.estimate_speed_profile(x, fs, 30, (24.5, 25.5))
    assert np.max(np.abs(sp.speed_hz / f - 1)) < 5e-5


def run_up_through_a_resonance(depth, f_res_hz, width_hz):
    """The 8 → 12 Hz run-up (t, speed [Hz], signal) whose 1×GMF line a resonance takes down by ``depth`` around
    the speed ``f_res_hz`` (Gaussian in speed, ``width_hz``), 2×GMF 0.5, order 26 0.1, noise σ 0.02."""
    t, f, th = run_up()
    a1 = 1.0 - depth * np.exp(-((f - f_res_hz) / width_hz) ** 2)
    x = a1 * np.cos(2 * np.pi * Z * th) + 0.5 * np.cos(2 * np.pi * 2 * Z * th) \
        + 0.1 * np.cos(2 * np.pi * (Z + 1) * th) + np.random.default_rng(2).normal(0.0, 0.02, t.size)
    return t, f, x


def test_speed_profile_survives_a_resonance_that_swallows_the_tracked_line():
    # the 8 → 12 Hz run-up with its 1×GMF line nearly gone around 10 Hz (down to 2 %: an anti-resonance of the
    # transfer path) and 2×GMF at 0.5 beside it: the line's harmonics in the demodulation keep the speed within
    # 0.1 % of the analytic one everywhere; the line alone loses it there (> 1 %)
    t, f, x = run_up_through_a_resonance(0.98, 10.0, 0.4)
    both = sig.estimate_speed_profile(x, FS, Z, (7.0, 13.0))
    alone = sig.estimate_speed_profile(x, FS, Z, (7.0, 13.0), harmonics=1)
    assert np.max(np.abs(both.speed_hz / f - 1)) < 1e-3
    assert np.max(np.abs(alone.speed_hz / f - 1)) > 1e-2


def test_speed_profile_at_the_record_ends_beside_a_line_one_order_away():
    # the CLI's run-up record (5 kHz, 480 → 720 rpm; 1×GMF 0.8, its shaft sideband 0.1 one order away, 2×GMF 0.2)
    # in noise σ 0.01: at the record's ends the sideband leaked into the one-sided demodulation (0.015 % off at
    # the first samples) and the end windows' degree-7 slope scattered too much to correct it. Taking the other
    # lines out at the ends and choosing the end polynomial's degree by BIC keeps every sample within 0.01 %
    # (0.0027 % measured at the start; 12 noise seeds: mean 0.0030 %, worst 0.0073 %). Reference: the analytic
    # speed 8 + 2t/3 Hz
    fs = 5000.0
    t = np.arange(int(6 * fs)) / fs
    f, th = 8.0 + (2.0 / 3.0) * t, 8.0 * t + t ** 2 / 3.0
    x = 0.8 * np.cos(2 * np.pi * Z * th) + 0.1 * np.cos(2 * np.pi * (Z + 1) * th) \
        + 0.2 * np.cos(2 * np.pi * 2 * Z * th) + np.random.default_rng(8).normal(0, 0.01, t.size)
    sp = sig.estimate_speed_profile(x, fs, Z, (7.5, 12.5), separation_orders=1.0)
    assert np.max(np.abs(sp.speed_hz / f - 1)) < 1e-4


def test_speed_profile_follows_a_resonance_crossed_near_the_record_start():
    # 1×GMF down to 10 % at 8.33 Hz, 0.5 s after the start of the 8 → 12 Hz run-up (2×GMF 0.5, order 26 0.1,
    # noise σ 0.02): with constant amplitudes in the end window the start read 0.032 % off; the tracked harmonics'
    # magnitude envelopes there follow the dip: every sample within 0.025 % (0.012 % measured). Reference: the
    # analytic speed
    t, f, x = run_up_through_a_resonance(0.9, 8.33, 0.15)
    sp = sig.estimate_speed_profile(x, FS, Z, (7.0, 13.0))
    assert np.max(np.abs(sp.speed_hz / f - 1)) < 2.5e-4


def test_time_synchronous_average_keeps_the_shaft_synchronous_part():
    # the pinion's signal (orders 25, 50 and a local tooth fault: a short pulse once per revolution) plus the
    # mate's mesh sidebands at non-integer pinion orders (32-tooth gear: orders k·25/32) and noise: the TSA over
    # n revolutions keeps the pinion part; the rest falls as 1/√n
    t, f, th = run_up(t_end=20.0, f_start=10.0, f_end=10.0)
    rng = np.random.default_rng(3)
    pulse = np.exp(-0.5 * ((np.mod(th, 1.0) - 0.3) / 0.004) ** 2)
    own = np.cos(2 * np.pi * Z * th) + 0.3 * np.cos(2 * np.pi * 2 * Z * th) + 0.5 * pulse
    x = own + 0.5 * np.cos(2 * np.pi * Z * (25 / 32) * th) + rng.normal(0, 0.5, t.size)
    _, xa, spr = sig.angular_resample(x, FS, f)
    tsa, n = sig.time_synchronous_average(xa, spr)
    assert n == int(np.floor(th[-1]))            # 199 whole revolutions in 20 s − 1 sample
    ref = np.cos(2 * np.pi * Z * np.arange(spr) / spr) + 0.3 * np.cos(2 * np.pi * 2 * Z * np.arange(spr) / spr) \
        + 0.5 * np.exp(-0.5 * ((np.arange(spr) / spr - 0.3) / 0.004) ** 2)
    # noise 0.5/√200 = 0.035 per sample; the non-synchronous line averages to ≲ 0.5/200 per sample
    assert np.sqrt(np.mean((tsa - ref) ** 2)) < 0.05


def test_condition_indicators_against_their_closed_forms():
    spr = 1024
    th = np.arange(spr) / spr
    healthy = np.cos(2 * np.pi * Z * th) + 0.3 * np.cos(2 * np.pi * 2 * Z * th + 0.4)
    # FM0: peak-to-peak over Σ mesh amplitudes; for these two harmonics p-p = max − min of the sum (sampled)
    ci = sig.condition_indicators(healthy + 0.05 * np.cos(2 * np.pi * (Z + 1) * th), Z)
    assert ci.fm0 == pytest.approx(np.ptp(healthy + 0.05 * np.cos(2 * np.pi * (Z + 1) * th)) / 1.3, rel=1e-9)
    # SER: the one sideband of 0.05 over the 1×GMF line of 1.0
    assert ci.ser == pytest.approx(0.05, rel=1e-9)
    # the difference signal removes mesh harmonics and their first sidebands: nothing but round-off left here
    assert np.max(np.abs(ci.difference)) < 1e-12
    # FM4 of a difference signal that is one sine (order 7: not regular) is the kurtosis of a sine, 3/2
    ci = sig.condition_indicators(healthy + 0.2 * np.cos(2 * np.pi * 7 * th), Z)
    assert ci.fm4 == pytest.approx(1.5, rel=1e-9)
    assert ci.na4 == pytest.approx(1.5, rel=1e-9)           # no history: the residual's own kurtosis
    # NA4 normalised by a run history whose residual variance was 4× lower: 16× larger
    v = float(np.mean(ci.residual ** 2))
    mean_var = (999 * v / 4 + v) / 1000                     # this record's variance joins the history
    assert sig.condition_indicators(healthy + 0.2 * np.cos(2 * np.pi * 7 * th), Z, history_residual_var=[v / 4] * 999
                                    ).na4 == pytest.approx(1.5 * (v / mean_var) ** 2, rel=1e-9)
    # a local fault (a narrow pulse) makes the difference signal peaky: FM4 well above the Gaussian 3
    pulse = np.exp(-0.5 * ((th - 0.3) / 0.003) ** 2)
    assert sig.condition_indicators(healthy + 0.3 * pulse, Z).fm4 > 10


def test_m6a_m8a_of_a_sine_and_of_a_sum_of_sines_are_their_closed_forms():
    # Martin's M6A/M8A: normalised 6th/8th moments of the difference signal. Reference (independent): the moments
    # of K equal sines at orders no signed sum of ≤ 8 of which vanishes (5·9^j: base-9 digits; aliasing-free
    # since 8·3645 < 32768) equal those of K independent random-phase sines, from the cumulants of one sine
    # (κ2 = 1/2, κ4 = −3/8, κ6 = 5/4, κ8 = −1155/128 for unit amplitude) added K times:
    #   M6 = 15 − 22.5/K + 10/K²,  M8 = 105 − 315/K + 358.75/K² − 144.375/K³  (K = 1: 5/2 and 35/8; K → ∞: the
    # Gaussian 15 and 105). None of these orders is a shaft order 1–3, a mesh harmonic or its first sideband.
    spr = 32768
    th = np.arange(spr) / spr
    healthy = np.cos(2 * np.pi * Z * th) + 0.3 * np.cos(2 * np.pi * 2 * Z * th + 0.4)
    for k in (1, 2, 4):
        d = sum(0.2 * np.cos(2 * np.pi * 5 * 9 ** j * th + 0.3 * j + 0.1) for j in range(k))
        ci = sig.condition_indicators(healthy + d, Z)
        assert ci.fm4 == pytest.approx(3 - 1.5 / k, rel=1e-9)
        assert ci.m6a == pytest.approx(15 - 22.5 / k + 10 / k ** 2, rel=1e-9)
        assert ci.m8a == pytest.approx(105 - 315 / k + 358.75 / k ** 2 - 144.375 / k ** 3, rel=1e-9)
    assert sig.normalised_moment(np.ones(16), 6) != sig.normalised_moment(np.ones(16), 6)     # constant: NaN


def test_m6a_m8a_of_a_gaussian_difference_signal_are_15_and_105():
    # a TSA of white Gaussian noise: its difference signal (a linear projection) is Gaussian, whose normalised
    # 6th and 8th moments are 15 and 105 (independent). Sampling error of m6/m2³ and m8/m2⁴ over N samples
    # (delta method, iid): 78.2/√N and 1290/√N, i.e. 0.51 % and 1.2 % for N = 2^20; the band is 4 of them
    n = 2 ** 20
    ci = sig.condition_indicators(np.random.default_rng(1).normal(0.0, 1.0, n), Z)
    assert ci.m6a == pytest.approx(15.0, abs=4 * 78.2 / np.sqrt(n))
    assert ci.m8a == pytest.approx(105.0, abs=4 * 1290.0 / np.sqrt(n))
    assert ci.fm4 == pytest.approx(3.0, abs=4 * np.sqrt(24.0 / n))


def test_envelope_spectrum_of_an_amplitude_modulated_mesh_line():
    # A(1 + μ cos 2π f1 t) cos 2π GMF t: the envelope of the band around GMF is A(1 + μ cos 2πf1 t), its
    # spectrum reads A·μ at f1 (identity; the band ±3 f1 holds both sidebands)
    t = np.arange(int(FS * 2.0)) / FS
    f1, gmf = 10.0, 250.0
    x = 2.0 * (1 + 0.25 * np.cos(2 * np.pi * f1 * t)) * np.cos(2 * np.pi * gmf * t) + 0.5 * np.cos(2 * np.pi * 900 * t)
    env = sig.envelope_spectrum(x, FS, gmf, 6 * f1)
    assert env.amplitude_at(f1, search_bins=0).amplitude == pytest.approx(0.5, rel=5e-3)
    with pytest.raises(ParameterError, match="bandwidth_hz"):
        sig.envelope_spectrum(x, FS, gmf, 600.0)


@pytest.mark.slow      # ≈ 14 s under load: outside the default suite's budget, run in CI's selection
def test_spectrum_cli_orders_of_a_run_up_from_its_speed_channel(tmp_path, capsys):
    # a run-up 8 → 12 Hz of the 25-tooth pinion in a results-style file with a speed channel [rad/s]: in the order
    # domain the mesh line (0.8) and its sideband (0.1) read their amplitudes to 0.5 % (references: the
    # synthetic amplitudes); the time spectrum smears them
    import json

    from gearbox_mbs.cli import main
    from gearbox_mbs.io import save_npz_atomic
    t, f, th = run_up()
    x = 0.8 * np.cos(2 * np.pi * Z * th) + 0.1 * np.cos(2 * np.pi * (Z + 1) * th) \
        + np.random.default_rng(8).normal(0, 1e-3, t.size)
    p = tmp_path / "runup.npz"
    save_npz_atomic(p, {"time": t, "housing_acc.seat.x": x, "speed.input": 2 * np.pi * f})
    assert main(["spectrum", str(p), "--teeth", "25", "--speed-rpm", "600", "--speed-exact", "--orders",
                 "--speed-channel", "speed.input", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["orders"]
    lines = {r["label"]: r for r in out["lines"]}
    assert lines["1xGMF"]["amplitude"] == pytest.approx(0.8, rel=5e-3) and lines["1xGMF"]["order"] == 25
    assert lines["1xGMF+1xf1"]["amplitude"] == pytest.approx(0.1, rel=5e-3)
    assert out["n_revolutions"] == int(np.floor(th[-1])) and out["ser"] == pytest.approx(0.1 / 0.8, rel=5e-3)
    assert main(["spectrum", str(p), "--orders", "--json"]) == 2        # no gear given
    assert "--orders" in capsys.readouterr().err
