"""Accuracy of the least-squares line fit, the speed estimate and the order domain on synthetic records:
prints the figures quoted in validation/signal.md (line fit vs the whole-period DFT) and
validation/field_data.md (speed, line table, AM/FM, run-up with and without a tacho, M6A/M8A).

Run: PYTHONPATH=. python validation/field_data_accuracy.py
"""

from __future__ import annotations

import numpy as np
import scipy.special

from gearbox_mbs.post import signal as sig

GMF, F1, F2 = 250.0, 10.0, 7.8125


def whole_period_dft(t, x, f):
    """The single-line estimator signal.line_component used before: rectangular DFT over the whole periods of f
    in the window, linear trend removed."""
    n = int(np.floor((t[-1] - t[0]) * f + 1e-6))
    keep = t <= t[0] + n / f - 0.5 * (t[1] - t[0])
    tt, xx = t[keep], x[keep]
    xx = xx - np.polyval(np.polyfit(tt, xx, 1), tt)
    return abs(2.0 * np.mean(xx * np.exp(-2j * np.pi * f * tt)))


def line_fit_vs_dft():
    fs = 10000.0
    t = 0.3 + np.arange(int(round(0.698 * fs))) / fs      # the 0.3 … 0.998 s window of the seed-002 runs
    print("## 0.698 s window, 10 kHz: line at GMF ∓ f2 read by the whole-period DFT / Hann peak / line fit")
    for name, true in (("pure 6850 N GMF line", {GMF: 6850.0}),
                       ("6850 N GMF + 40/25 N sidebands + 1500 N 2xGMF", {GMF: 6850.0, GMF - F2: 40.0, GMF + F2: 25.0,
                                                                          2 * GMF: 1500.0})):
        x = 12000.0 + sum(a * np.cos(2 * np.pi * f * t + 0.2 * f) for f, a in true.items())
        spec = sig.amplitude_spectrum(x, fs)
        fit = sig.fit_gear_lines(t, x, GMF, {"f1": F1, "f2": F2}, fmax_hz=3 * GMF)
        for f, lab in ((GMF - F2, "1xGMF-1xf2"), (GMF + F2, "1xGMF+1xf2"), (GMF, "1xGMF")):
            print(f"{name:48s} {lab:11s} true {true.get(f, 0.0):8.2f} N   DFT {whole_period_dft(t, x, f):8.2f} N"
                  f"   Hann {spec.amplitude_at(f, search_bins=0).amplitude:8.2f} N   fit {fit.amplitude_of(lab):10.6f} N"
                  f"   line_component {abs(sig.line_component(t, x, f, 0.3)):10.6f} N")


def speed_and_lines():
    fs, rpm = 25600.0, 2000.0
    f1, gmf = rpm / 60.0, 23 * rpm / 60.0
    t = np.arange(int(fs * 2.0)) / fs
    lines = {(1, 0): 1.0, (2, 0): 0.4, (3, 0): 0.15, (1, -1): 0.1, (1, 1): 0.08, (2, -2): 0.05, (0, 1): 0.2}
    print("\n## speed from the data: 23 teeth, nominal 2000 rpm, 25.6 kHz, 2 s, noise σ = 1e-3 (lines 0.05–1)")
    print("offset  | speed error [%] | stated σ [%] | worst line amplitude error [%]")
    for off in (1e-4, -8e-5, 1e-3, 1e-2, -1e-2):
        r = 1 + off
        x = np.random.default_rng(1).normal(0, 1e-3, t.size)
        for (k, m), a in lines.items():
            x += a * np.cos(2 * np.pi * r * (k * gmf + m * f1) * t + 0.37 * (k + 1))
        est = sig.estimate_speed(t, x, gmf, {"f1": f1})
        fit = sig.fit_gear_lines(t, x, est.mesh_frequency_hz, est.shaft_frequencies_hz, fmax_hz=4 * gmf)
        worst = 0.0
        for (k, m), a in lines.items():
            lab = f"{m}xf1" if k == 0 else f"{k}xGMF" + ("" if m == 0 else f"{'+' if m > 0 else '-'}{abs(m)}xf1")
            worst = max(worst, abs(fit.amplitude_of(lab) / a - 1))
        print(f"{100 * off:+.3f} % | {100 * (est.ratio - r):+.2e} | {100 * est.ratio_std:.1e} | {100 * worst:.3f}")
    beta = 0.8
    x = np.cos(2 * np.pi * gmf * t + beta * np.sin(2 * np.pi * f1 * t)) + np.random.default_rng(5).normal(0, 1e-4, t.size)
    est = sig.estimate_speed(t, x, gmf, {"f1": f1})
    fit = sig.fit_gear_lines(t, x, est.mesh_frequency_hz, est.shaft_frequencies_hz, fmax_hz=1.5 * gmf, n_sidebands=5)
    err = max(abs(fit.amplitude_of("1xGMF" if n == 0 else f"1xGMF{'+' if n > 0 else '-'}{abs(n)}xf1")
                  / abs(scipy.special.jv(n, beta)) - 1) for n in range(-3, 4))
    print(f"FM β = 0.8: sidebands n = −3…3 against |J_n(β)|: worst {100 * err:.3f} %, speed {100 * (est.ratio - 1):+.1e} %")


def run_up():
    fs = 20000.0
    t = np.arange(int(fs * 6.0)) / fs
    f = 8.0 + (4.0 / 6.0) * t
    th = 8.0 * t + (2.0 / 6.0) * t ** 2
    x = np.cos(2 * np.pi * 25 * th) + 0.3 * np.cos(2 * np.pi * 50 * th + 1.0) + 0.1 * np.cos(2 * np.pi * 24 * th)
    ang, xa, spr = sig.angular_resample(x, fs, f)
    spec = sig.order_spectrum(xa, spr)
    print("\n## run-up 8 → 12 Hz (480 → 720 rpm) in 6 s: order spectrum from the speed profile")
    for o, a in ((25, 1.0), (50, 0.3), (24, 0.1)):
        print(f"order {o}: {spec.amplitude_at(o, search_bins=0).amplitude:.5f} (true {a})")
    tspec = sig.amplitude_spectrum(x, fs)
    print(f"time spectrum, largest bin near the mesh line: {tspec.amplitude[(tspec.frequency_hz > 190) & (tspec.frequency_hz < 310)].max():.4f}")


def run_up_without_tacho():
    fs, z = 20000.0, 25
    t = np.arange(int(fs * 6.0)) / fs
    f = 8.0 + (4.0 / 6.0) * t
    th = 8.0 * t + (2.0 / 6.0) * t ** 2
    lines = {z: 1.0, 2 * z: 0.3, z - 1: 0.1, z + 1: 0.08, 1: 0.2, z * 25 / 32: 0.1}
    print("\n## run-up 8 → 12 Hz in 6 s without a tacho: speed profile from the order-25 line (ridge + phase "
          "demodulation)")
    print("noise σ | ridge speed error [%] | speed error [%] (max over every sample) | worst order error [%] "
          "(orders 25, 50, 24, 26, 1) | same with the true speed [%]")
    for noise in (0.0, 0.02, 0.1, 0.3):
        x = sum(a * np.cos(2 * np.pi * o * th + 0.1 * o) for o, a in lines.items()) \
            + np.random.default_rng(2).normal(0.0, noise, t.size)
        sp = sig.estimate_speed_profile(x, fs, z, (7.0, 13.0), separation_orders=25 / 32)
        ridge = np.max(np.abs(sp.ridge_speed_hz / np.interp(sp.ridge_time_s, t, f) - 1))
        worst = []
        for speed in (sp.speed_hz, f):
            _, xa, spr = sig.angular_resample(x, fs, speed)
            spec = sig.order_spectrum(xa, spr)
            worst.append(max(abs(spec.amplitude_at(o, search_bins=0).amplitude / lines[o] - 1)
                             for o in (z, 2 * z, z - 1, z + 1, 1)))
        print(f"{noise:7.2f} | {100 * ridge:.1e} | {100 * np.max(np.abs(sp.speed_hz / f - 1)):.1e} | "
              f"{100 * worst[0]:.3f} | {100 * worst[1]:.3f}")


def speed_profile_shapes():
    fs, z = 20000.0, 25
    print("\n## speed profile without a tacho, other shapes: 1×GMF 0.5, 2×GMF 1.0 (stronger), order 26 0.1, noise 0.05")
    print("| profile | band [Hz] | speed error, every sample [%] | the inner 90 % [%] | orders 25, 50, 26 [%] |")
    t8 = np.arange(int(fs * 8.0)) / fs
    t6 = np.arange(int(fs * 6.0)) / fs
    cases = (("linear 8 → 12 Hz in 6 s", t6, 8 + (2 / 3) * t6, (7.0, 13.0)),
             ("accelerating 5 → 15 Hz, 5 + 10 (t/8)²", t8, 5 + 10 * (t8 / 8) ** 2, (4.0, 16.0)),
             ("run-down 15 → 6 Hz, 6 + 9 exp(−t/3)", t8, 6 + 9 * np.exp(-t8 / 3), (5.0, 16.0)),
             ("fluctuating 10 + sin(2π·0.25 t) Hz", t8, 10 + np.sin(2 * np.pi * 0.25 * t8), (8.5, 11.5)))
    for name, t, f, band in cases:
        th = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) / fs)])
        x = 0.5 * np.cos(2 * np.pi * z * th) + 1.0 * np.cos(2 * np.pi * 2 * z * th) \
            + 0.1 * np.cos(2 * np.pi * (z + 1) * th) + np.random.default_rng(0).normal(0, 0.05, t.size)
        sp = sig.estimate_speed_profile(x, fs, z, band)
        err = np.abs(sp.speed_hz / f - 1)
        inner = (t > 0.05 * t[-1]) & (t < 0.95 * t[-1])
        _, xa, spr = sig.angular_resample(x, fs, sp.speed_hz)
        spec = sig.order_spectrum(xa, spr)
        orders = " / ".join(f"{100 * (spec.amplitude_at(o, search_bins=0).amplitude / a - 1):+.3f}"
                            for o, a in ((z, 0.5), (2 * z, 1.0), (z + 1, 0.1)))
        print(f"| {name} | {band[0]:g}–{band[1]:g} | {100 * err.max():.2g} | {100 * err[inner].max():.2g} | {orders} |")


def moments():
    spr, z = 32768, 25
    th = np.arange(spr) / spr
    print("\n## M6A / M8A of the difference signal: K equal sines at orders 5·9^j (closed form) and Gaussian noise")
    for k in (1, 2, 4):
        d = sum(0.2 * np.cos(2 * np.pi * 5 * 9 ** j * th + 0.3 * j) for j in range(k))
        ci = sig.condition_indicators(np.cos(2 * np.pi * z * th) + d, z)
        print(f"K = {k}: M6A {ci.m6a:.12g} (closed form {15 - 22.5 / k + 10 / k ** 2:.12g}), "
              f"M8A {ci.m8a:.12g} ({105 - 315 / k + 358.75 / k ** 2 - 144.375 / k ** 3:.12g})")
    ci = sig.condition_indicators(np.random.default_rng(1).normal(0.0, 1.0, 2 ** 20), z)
    print(f"Gaussian, 2^20 samples: FM4 {ci.fm4:.4f} (3), M6A {ci.m6a:.3f} (15 ± 0.08), M8A {ci.m8a:.2f} (105 ± 1.3)")


def speed_profile_hard_cases():
    """The speed profile where a run-up is hardest: strong lines one order away, noise, resonances, near-constant
    speed (the cases of tests/post/test_orders.py and tests/cli/test_spectrum.py, and noisier variants of the
    latter over 12 noise seeds). References: the analytic profiles."""
    print("\n## speed profile without a tacho, hard cases (every sample / inner 90 % / first sample [%])")

    def errors(sp, f, t):
        e = 100 * np.abs(sp.speed_hz / f - 1)
        inner = (t > 0.05 * t[-1]) & (t < 0.95 * t[-1])
        return e.max(), e[inner].max(), e[0]

    fs, z = 20000.0, 25
    t = np.arange(int(fs * 6.0)) / fs
    f = 8.0 + (2.0 / 3.0) * t
    th = 8.0 * t + t ** 2 / 3.0
    dip = 1.0 - 0.98 * np.exp(-((f - 10.0) / 0.4) ** 2)          # 1×GMF swallowed around 10 Hz
    early = 1.0 - 0.9 * np.exp(-((f - 8.33) / 0.15) ** 2)        # 1×GMF down to 10 % 0.5 s after the start
    for name, a1 in (("resonance swallows 1×GMF at 10 Hz", dip), ("resonance 0.5 s after the start", early)):
        x = a1 * np.cos(2 * np.pi * z * th) + 0.5 * np.cos(2 * np.pi * 2 * z * th) \
            + 0.1 * np.cos(2 * np.pi * (z + 1) * th) + np.random.default_rng(2).normal(0.0, 0.02, t.size)
        print(f"{name}: %.4f / %.4f / %.4f" % errors(sig.estimate_speed_profile(x, fs, z, (7.0, 13.0)), f, t))
    t8 = np.arange(int(fs * 8.0)) / fs
    f = 25.0 * (1 + 0.002 * np.sin(2 * np.pi * 0.1 * t8))
    th = 25.0 * t8 + 25.0 * 0.002 * (1 - np.cos(2 * np.pi * 0.1 * t8)) / (2 * np.pi * 0.1)
    x = np.cos(2 * np.pi * 30 * th) + 0.3 * np.cos(2 * np.pi * 60 * th) + 0.1 * np.cos(2 * np.pi * 31 * th) \
        + np.random.default_rng(0).normal(0, 0.1, t8.size)
    print("near-constant 25 Hz ± 0.2 %%, noise 0.1: %.4f / %.4f / %.4f"
          % errors(sig.estimate_speed_profile(x, fs, 30, (24.5, 25.5)), f, t8))
    # the CLI test's record: 5 kHz, 480 → 720 rpm, 1×GMF 0.8 and its sideband 0.1 one order away (separation 1)
    fs = 5000.0
    t = np.arange(int(fs * 6.0)) / fs
    f = 8.0 + (2.0 / 3.0) * t
    th = 8.0 * t + t ** 2 / 3.0
    for second in (0.0, 0.2):
        for noise in (1e-3, 1e-2, 3e-2):
            e = np.array([errors(sig.estimate_speed_profile(
                0.8 * np.cos(2 * np.pi * z * th) + 0.1 * np.cos(2 * np.pi * (z + 1) * th)
                + second * np.cos(2 * np.pi * 2 * z * th) + np.random.default_rng(seed).normal(0, noise, t.size),
                fs, z, (7.5, 12.5), separation_orders=1.0), f, t) for seed in range(12)])
            print(f"CLI record, 2×GMF {second}, noise {noise:g} (12 seeds, mean; worst every-sample "
                  f"{e[:, 0].max():.4f}): %.4f / %.4f / %.4f" % tuple(e.mean(axis=0)))


if __name__ == "__main__":
    line_fit_vs_dft()
    speed_and_lines()
    run_up()
    run_up_without_tacho()
    speed_profile_shapes()
    speed_profile_hard_cases()
    moments()
