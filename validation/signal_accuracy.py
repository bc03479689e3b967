"""Accuracy of gearbox_mbs.post.signal on synthetic tones: prints the figures quoted in validation/signal.md.

Run: PYTHONPATH=. python validation/signal_accuracy.py
"""

from __future__ import annotations

import numpy as np

from gearbox_mbs.post import signal as sig

FS, N = 5000.0, 10000
T = np.arange(N) / FS
DF = FS / N


def tone_errors(window: str, offsets=np.linspace(0.0, 0.5, 11), a=3.0, ph=-1.1):
    raw, amp, frq, pha = [], [], [], []
    for d in offsets:
        f0 = 251.0 + d * DF
        s = sig.amplitude_spectrum(a * np.cos(2 * np.pi * f0 * T + ph), FS, window)
        (p,) = sig.find_peaks(s, n_peaks=1)
        raw.append(20 * np.log10(s.amplitude.max() / a))
        amp.append(abs(p.amplitude / a - 1))
        frq.append(abs(p.frequency_hz - f0) / DF)
        pha.append(abs(np.angle(np.exp(1j * (p.phase_rad - ph)))))
    return min(raw), max(amp), max(frq), max(pha)


def main():
    print(f"{'window':<16}{'worst bin reading [dB]':>24}{'refined |ΔA/A|':>16}{'|Δf| [bin]':>12}{'|Δφ| [rad]':>12}")
    for w in ("hann", "flattop", "blackmanharris", "boxcar"):
        r, a, f, p = tone_errors(w)
        print(f"{w:<16}{r:24.3f}{a:16.1e}{f:12.1e}{p:12.1e}")
    rng = np.random.default_rng(1)
    x = rng.normal(0, 2.0, 2 ** 17)
    f, p = sig.welch_psd(x, FS, nperseg=4096)
    print(f"Welch: ∫PSD df / variance = {np.sum(p) * (f[1] - f[0]) / np.var(x):.4f} (white noise, 2^17 samples)")
    t = np.arange(int(10 * 2000.0)) / 2000.0
    phase = 2 * np.pi * (5.0 * t + 0.05 * t ** 2)
    wf = sig.waterfall(0.8 * np.cos(25 * phase), 2000.0, segment_s=0.5, overlap=0.5, speed_hz=5.0 + 0.1 * t)
    _, a25 = sig.order_track(wf, 25)
    print(f"run-up order 25 (0.6 bin sweep per slice): amplitude error max {np.max(np.abs(a25 / 0.8 - 1)):.2%}")


if __name__ == "__main__":
    main()
