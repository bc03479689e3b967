"""Spectral analysis of simulated and measured gearbox signals (scipy.signal underneath).

Everything here works on a uniformly sampled 1-D signal ``x`` [unit of the signal] with sampling rate
``fs_hz`` [Hz]:

- :func:`steady_window` — drop the load ramp (keep t ≥ t_start), optionally trim to whole periods;
- :func:`amplitude_spectrum` — one-sided *amplitude* spectrum: a pure sine of amplitude A reads A at its
  bin (window coherent gain corrected), phases referenced to the first sample;
- :func:`welch_psd` — one-sided power spectral density [unit²/Hz] (its integral is the variance);
  :func:`welch_amplitude_spectrum` — the RMS average of segment amplitude spectra (a sine reads A);
- :func:`find_peaks` — spectral lines with frequency and amplitude refined between bins (exact for one
  tone with the window used, whatever the window);
- :func:`gear_lines` / :func:`label_peaks` — explain lines as ``1xGMF``, ``2xGMF``, ``1xGMF+1xf1``,
  ``1xGMF-2xf2``, ``1xf1`` … or ``None``;
- :func:`phase_at` / :func:`cross_phase` — phase of a line, phase of one channel against another;
- :func:`fit_lines` / :func:`fit_gear_lines` — amplitudes and phases of many lines at once by least squares
  (no leakage between them), with noise floor, SNR and standard errors;
- :func:`estimate_speed` — the running speed of a record from its gear lines near a nominal speed;
- :func:`order_axis`, :func:`waterfall`, :func:`order_track` — orders and run-up (STFT) analysis;
- :func:`speed_from_tacho`, :func:`estimate_speed_profile` (run-up without a tacho), :func:`angular_resample`, :func:`order_spectrum`,
  :func:`time_synchronous_average`, :func:`condition_indicators` (FM0, FM4, NA4, M6A, M8A, SER),
  :func:`envelope_signal`, :func:`envelope_spectrum` — the order domain.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import math

import numpy as np
import scipy.fft
import scipy.linalg
import scipy.optimize
import scipy.signal
import scipy.sparse

from gearbox_mbs.errors import ParameterError, check_int, check_real

__all__ = [
    "Spectrum", "Peak", "GearLine", "Waterfall",
    "steady_window", "amplitude_spectrum", "welch_psd", "welch_amplitude_spectrum", "find_peaks", "refine_peak", "refine_line_frequency",
    "gear_lines", "noise_floor", "significant_peaks", "FLOOR_MARGIN_DB",
    "label_frequency", "label_peaks", "phase_at", "cross_phase", "LineFit", "LINE_FIT_WINDOWS", "fit_lines",
    "fit_gear_lines", "SpeedEstimate", "estimate_speed", "line_component", "order_axis", "waterfall", "order_track",
    "speed_from_tacho", "SpeedProfile", "estimate_speed_profile", "shaft_angle", "angular_resample", "order_spectrum", "time_synchronous_average", "ConditionIndicators",
    "condition_indicators", "normalised_moment", "envelope_signal", "envelope_spectrum", "annotate_lines", "spectrum_figure",
]


def _as_signal(x, name: str = "x") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ParameterError(name, f"array of shape {a.shape}", "must be a 1-D signal")
    if a.size < 8:
        raise ParameterError(name, f"{a.size} samples", "must hold at least 8 samples")
    if not np.all(np.isfinite(a)):
        raise ParameterError(name, "array with NaN/inf", "must be finite everywhere")
    return a


def _one_sided_amplitude(X: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Peak amplitudes from the rfft ``X`` (last axis) of a signal windowed by ``w``: c·|X_k| / Σw with
    c = 2, except c = 1 at DC and at Nyquist (even window length)."""
    amp = np.abs(X) * (2.0 / np.sum(w))
    amp[..., 0] *= 0.5
    if w.size % 2 == 0:
        amp[..., -1] *= 0.5
    return amp


def _window(window, n: int) -> np.ndarray:
    try:
        return np.asarray(scipy.signal.get_window(window, n, fftbins=True), dtype=float)
    except (ValueError, TypeError) as err:
        raise ParameterError("window", window, f"must be a scipy.signal window name ({err})") from None


# ---------------------------------------------------------------------------------------------- windows
def steady_window(x, fs_hz: float, t_start_s: float = 0.0, *, t0_s: float = 0.0,
                  period_s: float | None = None) -> np.ndarray:
    """Samples of the steady state: those with time ≥ ``t_start_s``.

    Parameters
    ----------
    x : array [unit]
        Signal sampled at ``t0_s + n / fs_hz``.
    fs_hz : float [Hz]
        Sampling rate.
    t_start_s : float [s]
        Start of the steady state (end of the load ramp plus the decay of the transient), in
        [min(0, ``t0_s``), time of the last sample].
    t0_s : float [s]
        Time of the first sample.
    period_s : float [s], optional
        If given, the window is shortened at its end to a whole number of these periods (e.g. the
        revolution of the slowest shaft) so that all lines that repeat with it fall on FFT bins.
    """
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    t_end = t0_s + (x.size - 1) / fs
    # inside the record: from 0 (or the first sample, if earlier) to the last sample
    ts = check_real("t_start_s", t_start_s, min(0.0, float(t0_s)), t_end, unit="s")
    i0 = max(0, int(np.ceil((ts - t0_s) * fs - 1e-9)))
    y = x[i0:]
    if period_s is not None:
        p = check_real("period_s", period_s, 0.0, lo_open=True, unit="s")
        n_per = int(np.floor(y.size / (p * fs) + 1e-9))
        if n_per < 1:
            raise ParameterError("period_s", period_s,
                                 f"must be ≤ the steady window length {y.size / fs:g} s")
        y = y[: int(round(n_per * p * fs))]
    if y.size < 8:
        raise ParameterError("t_start_s", t_start_s, "leaves fewer than 8 samples; choose an earlier start")
    return y


# ------------------------------------------------------------------------------------- amplitude spectrum
@dataclass(frozen=True, eq=False)
class Spectrum:
    """One-sided amplitude spectrum.

    Attributes
    ----------
    frequency_hz : ndarray [Hz]
        Bin frequencies k·fs/N, k = 0 … N/2.
    amplitude : ndarray [unit of the signal]
        Peak amplitude per bin: a sine A·cos(2πf t + φ) on a bin reads A (DC reads the mean).
    phase_rad : ndarray [rad]
        Phase per bin, referenced to the first sample of the analysed window (cosine convention).
    window : str
        Window name (scipy.signal.get_window).
    fs_hz : float [Hz]
        Sampling rate.
    n_samples : int
        Window length N (samples).
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    phase_rad: np.ndarray
    window: str
    fs_hz: float
    n_samples: int
    _raw: np.ndarray = field(repr=False, default=None)  # complex rfft of the windowed signal
    _w: np.ndarray = field(repr=False, default=None)    # the window itself

    @property
    def df_hz(self) -> float:
        """Bin spacing fs/N [Hz]."""
        return self.fs_hz / self.n_samples

    def orders(self, shaft_frequency_hz: float) -> np.ndarray:
        """Frequency axis in orders of a shaft turning at ``shaft_frequency_hz`` [Hz] → [-]."""
        return order_axis(self.frequency_hz, shaft_frequency_hz)

    def amplitude_at(self, frequency_hz: float, search_bins: int = 2) -> "Peak":
        """The line nearest ``frequency_hz`` [Hz]: largest bin within ±``search_bins``, refined."""
        k = int(round(frequency_hz / self.df_hz))
        lo, hi = max(1, k - search_bins), min(self.amplitude.size - 1, k + search_bins + 1)
        if lo >= hi:
            raise ParameterError("frequency_hz", frequency_hz, f"must be in (0, {self.fs_hz / 2:g}] Hz")
        kk = lo + int(np.argmax(self.amplitude[lo:hi]))
        return refine_peak(self, kk)


def amplitude_spectrum(x, fs_hz: float, window: str = "hann", *, detrend: str | None = "constant") -> Spectrum:
    """One-sided amplitude spectrum with window (coherent-gain) correction.

    Parameters
    ----------
    x : array [unit]
        Uniformly sampled signal (already cut to the steady state, see :func:`steady_window`).
    fs_hz : float [Hz]
        Sampling rate.
    window : str
        scipy.signal window: ``"hann"`` (default: good resolution of sidebands), ``"flattop"`` (bin
        amplitudes within 0.01 dB even between bins, but a 9-bin wide main lobe), ``"boxcar"`` …
    detrend : {"constant", "linear", None}
        Trend removed before windowing (``"constant"`` removes the mean, so DC reads ≈ 0).

    Returns
    -------
    Spectrum
        amplitude[k] = c·|X_k| / Σw with c = 2 except c = 1 at DC and at Nyquist (even N).

    Notes
    -----
    Between bins a single window reads low by its scalloping loss (Hann up to 1.42 dB); the peak values of
    :func:`find_peaks` / :func:`refine_peak` correct for it.
    """
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    if detrend not in ("constant", "linear", None):
        raise ParameterError("detrend", detrend, "must be 'constant', 'linear' or None")
    if detrend is not None:
        x = scipy.signal.detrend(x, type=detrend)
    n = x.size
    w = _window(window, n)
    X = scipy.fft.rfft(w * x)
    f = scipy.fft.rfftfreq(n, 1.0 / fs)
    return Spectrum(f, _one_sided_amplitude(X, w), np.angle(X), str(window), fs, n, X, w)


# -------------------------------------------------------------------------------------------------- Welch
def _welch_segments(x, fs_hz, segment_s, nperseg, overlap) -> tuple[np.ndarray, float, int, float]:
    """The checked (signal, fs [Hz], segment length [samples], overlap [-]) of the Welch estimates; the segment
    from ``segment_s`` [s] or ``nperseg``, default a quarter of the record."""
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    ov = check_real("overlap", overlap, 0.0, 1.0, hi_open=True)
    if nperseg is None:
        nperseg = int(round(check_real("segment_s", segment_s, 0.0, lo_open=True, unit="s") * fs)) \
            if segment_s is not None else max(8, x.size // 4)
    return x, fs, check_int("nperseg", nperseg, 8, x.size), ov


def welch_psd(x, fs_hz: float, *, segment_s: float | None = None, nperseg: int | None = None,
              window: str = "hann", overlap: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectral density by Welch's method (scipy.signal.welch).

    Parameters
    ----------
    x : array [unit]
        Signal.
    fs_hz : float [Hz]
        Sampling rate.
    segment_s : float [s], optional
        Segment length (alternative to ``nperseg``); default a quarter of the record.
    nperseg : int, optional
        Segment length [samples].
    window : str
        scipy.signal window name.
    overlap : float [-]
        Segment overlap fraction in [0, 1).

    Returns
    -------
    frequency_hz : ndarray [Hz]
    psd : ndarray [unit²/Hz]
        Σ psd·Δf equals the mean windowed segment power, i.e. the variance for a stationary signal.
    """
    x, fs, nperseg, ov = _welch_segments(x, fs_hz, segment_s, nperseg, overlap)
    w = _window(window, nperseg)
    f, p = scipy.signal.welch(x, fs=fs, window=w, nperseg=nperseg, noverlap=int(ov * nperseg),
                              detrend="constant", scaling="density", return_onesided=True)
    return f, p


def welch_amplitude_spectrum(x, fs_hz: float, *, segment_s: float | None = None, nperseg: int | None = None,
                             window: str = "hann", overlap: float = 0.5) -> tuple[Spectrum, int]:
    """Welch-averaged *amplitude* spectrum: the RMS average of the amplitude spectra of overlapping segments
    (each detrended and windowed as :func:`amplitude_spectrum`) → (spectrum, number of segments).

    A stationary sine of amplitude A on a bin reads A (the ratios of neighbouring bins are those of one
    segment, so :func:`find_peaks` refines it between bins too); the noise of a bin reads its RMS with its
    scatter reduced by ≈ √(number of segments) — at the price of the resolution 1/segment. The phases are 0
    (not defined for an average). Segments as :func:`welch_psd` (the last partial one dropped).

    Parameters
    ----------
    x : array [unit]
    fs_hz : float [Hz]
    segment_s : float [s], optional
        Segment length (alternative to ``nperseg``); default a quarter of the record.
    nperseg : int, optional
        Segment length [samples].
    window : str
        scipy.signal window name.
    overlap : float [-]
        Segment overlap fraction in [0, 1).
    """
    x, fs, nperseg, ov = _welch_segments(x, fs_hz, segment_s, nperseg, overlap)
    hop = nperseg - int(ov * nperseg)
    w = _window(window, nperseg)
    segs = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::hop]
    segs = scipy.signal.detrend(segs, axis=1, type="constant")
    amp = _one_sided_amplitude(scipy.fft.rfft(segs * w, axis=1), w)
    avg = np.sqrt(np.mean(amp ** 2, axis=0))
    f = scipy.fft.rfftfreq(nperseg, 1.0 / fs)
    return Spectrum(f, avg, np.zeros_like(avg), str(window), fs, nperseg, None, w), int(segs.shape[0])


# -------------------------------------------------------------------------------------------------- peaks
@dataclass(frozen=True)
class Peak:
    """One spectral line.

    Attributes
    ----------
    frequency_hz : float [Hz]
        Line frequency, refined between bins.
    amplitude : float [unit of the signal]
        Line amplitude, corrected for the window's scalloping loss.
    phase_rad : float [rad]
        Line phase at the first sample of the window (cosine convention).
    label : str or None
        Gear-line label (``1xGMF``, ``1xGMF-1xf2``, ``2xf1`` …) or None if unexplained.
    bin : int
        Index of the largest bin of the line.
    """

    frequency_hz: float
    amplitude: float
    phase_rad: float = 0.0
    label: str | None = None
    bin: int = -1

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "amplitude": self.amplitude, "label": self.label,
                "phase_rad": self.phase_rad}


def _cosine_sum_coefficients(w: np.ndarray):
    """The coefficients a_m of ``w`` if it is one of the periodic cosine-sum windows of LINE_FIT_WINDOWS
    (w_n = Σ_m (−1)^m a_m cos(2π m n/N)), else None."""
    n = w.size
    idx = np.unique([0, 1, n // 3, n // 2, n - 1])
    for coef in LINE_FIT_WINDOWS.values():
        ref = sum((-1) ** m * a * np.cos(2 * np.pi * m * idx / n) for m, a in enumerate(coef))
        if float(np.max(np.abs(w[idx] - ref))) <= 1e-12:
            return coef
    return None


def _dirichlet_scalar(d: float, n: int) -> complex:
    """S(d) = Σ_{j<n} e^{−2πi d j/n} for one real offset (as :func:`_dirichlet`)."""
    r = round(d)
    num = math.sin(math.pi * (d - r)) * (1.0 if r % 2 == 0 else -1.0)
    q = d / n
    ratio = n * math.cos(math.pi * d) / math.cos(math.pi * q) if abs(q - round(q)) < 1e-12 else num / math.sin(math.pi * q)
    return ratio * complex(math.cos(math.pi * d * (n - 1) / n), -math.sin(math.pi * d * (n - 1) / n))


def _kernel_function(w: np.ndarray):
    """d ↦ W(d) = Σ w_n e^{-2πi d n/N} / Σ w, the normalised window transform at an offset of d bins; closed
    form for the cosine-sum windows (Σ_m (−1)^m a_m/2 [S(d − m) + S(d + m)] / (a_0 N), S the Dirichlet sum),
    the direct sum for any other."""
    coef = _cosine_sum_coefficients(w)
    n = w.size
    if coef is not None:
        def closed(d: float) -> complex:
            tot = coef[0] * _dirichlet_scalar(d, n)
            for m in range(1, len(coef)):
                tot += (-1) ** m * 0.5 * coef[m] * (_dirichlet_scalar(d - m, n) + _dirichlet_scalar(d + m, n))
            return tot / (coef[0] * n)
        return closed
    j = np.arange(n)
    sw = float(np.sum(w))
    return lambda d: complex(np.sum(w * np.exp(-2j * np.pi * d * j / n)) / sw)


def _kernel(w: np.ndarray, d: float) -> complex:
    """Normalised window transform W(d) = Σ w_n e^{-2πi d n/N} / Σ w at an offset of d bins."""
    return _kernel_function(w)(d)


def refine_peak(spec: Spectrum, k: int) -> Peak:
    """Frequency, amplitude and phase of the tone whose largest bin is ``k``.

    The offset d ∈ [−½, ½] bin of the tone from bin k is found from the ratio of the larger neighbour to
    bin k, solving |W(1−d)|/|W(d)| = ratio with the actual window's transform W (exact for one tone; for
    Hann it reproduces the classical d = (2r−1)/(r+1)). The amplitude is then |X_k|·2/Σw / |W(d)|.
    """
    amp = spec.amplitude
    if not 1 <= k < amp.size - 1:
        return Peak(float(spec.frequency_hz[k]), float(amp[k]), float(spec.phase_rad[k]), None, int(k))
    left, right = amp[k - 1], amp[k + 1]
    sgn = 1.0 if right >= left else -1.0
    ratio = (right if sgn > 0 else left) / amp[k] if amp[k] > 0 else 0.0
    kern = _kernel_function(spec._w)
    r0 = abs(kern(1.0))           # ratio for a tone exactly on bin k
    if ratio <= r0 + 1e-12:
        d = 0.0
    elif ratio >= 1.0:
        d = 0.5
    else:
        def g(dd):
            return abs(kern(1.0 - dd)) / max(abs(kern(dd)), 1e-300) - ratio
        d = scipy.optimize.brentq(g, 0.0, 0.5, xtol=1e-10)
    d *= sgn
    W = kern(d)
    a = float(amp[k] / abs(W))
    # X_k = (A/2) e^{iφ} conj(W(d))  ⇒  φ = arg X_k + arg W(d)
    ph = float(np.angle(np.exp(1j * (spec.phase_rad[k] + np.angle(W)))))
    return Peak(float((k + d) * spec.df_hz), a, ph, None, int(k))


def find_peaks(spec: Spectrum, *, n_peaks: int = 30, threshold_db: float = 50.0, fmin_hz: float = 0.0,
               fmax_hz: float | None = None, min_amplitude: float = 0.0) -> list[Peak]:
    """The strongest spectral lines, refined between bins, sorted by frequency.

    Parameters
    ----------
    spec : Spectrum
        Amplitude spectrum.
    n_peaks : int
        Keep at most this many (the largest) [-].
    threshold_db : float [dB]
        Ignore lines more than this below the largest line in [fmin_hz, fmax_hz].
    fmin_hz, fmax_hz : float [Hz]
        Frequency band searched (DC bin always excluded).
    min_amplitude : float [unit]
        Absolute floor.
    """
    n_peaks = check_int("n_peaks", n_peaks, 1)
    thr = check_real("threshold_db", threshold_db, 0.0)
    f = spec.frequency_hz
    fmax = f[-1] if fmax_hz is None else check_real("fmax_hz", fmax_hz, 0.0, lo_open=True, unit="Hz")
    band = (f > max(fmin_hz, 0.0)) & (f <= fmax)
    band[0] = False
    a = np.where(band, spec.amplitude, 0.0)
    if not np.any(a > 0):
        return []
    floor = max(a.max() * 10 ** (-thr / 20.0), min_amplitude)
    idx, _ = scipy.signal.find_peaks(a, height=floor)
    idx = idx[(idx > 0) & (idx < a.size - 1)]
    idx = idx[np.argsort(a[idx])[::-1][:n_peaks]]
    peaks = [refine_peak(spec, int(k)) for k in idx]
    return sorted(peaks, key=lambda p: p.frequency_hz)


def noise_floor(spec: Spectrum, frequency_hz: float, span_bins: int = 100) -> float:
    """RMS amplitude [unit] a bin of noise reads near ``frequency_hz`` [Hz]: sqrt(median(A_k²)/ln 2) over the
    bins within ±``span_bins`` of it, the 3 bins each side of it left out (robust to a few other lines; the
    median of ≈ 200 bins scatters by ≈ 7 % in power)."""
    k0 = int(round(frequency_hz / spec.df_hz))
    idx = np.arange(max(1, k0 - span_bins), min(spec.amplitude.size, k0 + span_bins + 1))
    idx = idx[np.abs(idx - k0) > 3]
    if idx.size == 0:
        return math.nan
    return float(np.sqrt(np.median(spec.amplitude[idx] ** 2) / math.log(2.0)))


def significant_peaks(spec: Spectrum, *, margin_db: float | None = None, false_alarm: float = 0.01,
                      **find_kw) -> list[Peak]:
    """:func:`find_peaks` whose largest bin stands above its local :func:`noise_floor` by more than noise alone
    would reach anywhere in the band searched.

    A bin of Gaussian noise exceeds k times its RMS with probability exp(−k²); over the n bins searched the
    largest does so with probability ≈ n·exp(−k²), so the default margin is k = sqrt(ln(n / ``false_alarm``))
    (≈ 3.9, 11.8 dB, for 37 500 bins and 1 %: noise shows a peak in 1 % of spectra). ``margin_db`` [dB] sets it
    instead.
    """
    f = spec.frequency_hz
    fmax = find_kw.get("fmax_hz") or f[-1]
    n = max(int(np.sum((f > find_kw.get("fmin_hz", 0.0)) & (f <= fmax))), 2)
    k = 10 ** (margin_db / 20.0) if margin_db is not None else \
        math.sqrt(math.log(n / check_real("false_alarm", false_alarm, 0.0, 1.0, lo_open=True, hi_open=True)))
    return [p for p in find_peaks(spec, **find_kw) if spec.amplitude[p.bin] >= k * noise_floor(spec, p.frequency_hz)]


def refine_line_frequency(spec: Spectrum, nominal_hz: float, rel_band: float = 0.02) -> Peak:
    """The strongest line within ±``rel_band``·``nominal_hz`` of ``nominal_hz`` [Hz], refined.

    Used to correct a roughly known speed from the measured mesh-frequency line before labelling (a
    recording's nominal 600 rpm may really be 597 rpm, which moves 1×GMF by 1.25 Hz, several bins).
    """
    f0 = check_real("nominal_hz", nominal_hz, 0.0, spec.fs_hz / 2, lo_open=True, unit="Hz")
    rb = check_real("rel_band", rel_band, 0.0, 0.5, lo_open=True)
    lo = max(1, int(np.floor(f0 * (1 - rb) / spec.df_hz)))
    hi = min(spec.amplitude.size - 2, int(np.ceil(f0 * (1 + rb) / spec.df_hz)))
    if hi < lo:
        raise ParameterError("nominal_hz", nominal_hz, "band is outside the spectrum")
    k = lo + int(np.argmax(spec.amplitude[lo:hi + 1]))
    return refine_peak(spec, k)


# ------------------------------------------------------------------------------------------------- labels
@dataclass(frozen=True)
class GearLine:
    """A frequency where a gear line is expected.

    Attributes
    ----------
    frequency_hz : float [Hz]
    label : str
        ``kxGMF``, ``kxGMF+mxNAME``, ``kxGMF-mxNAME`` or ``mxNAME`` (NAME a shaft, e.g. f1).
    complexity : int
        Preference when two explanations fit equally well (smaller is simpler).
    """

    frequency_hz: float
    label: str
    complexity: int


def gear_lines(mesh_frequency_hz: float | None, shaft_frequencies_hz: Mapping[str, float] | None = None, *,
               n_harmonics: int = 6, n_sidebands: int = 3, n_shaft_harmonics: int = 6,
               fmax_hz: float | None = None) -> list[GearLine]:
    """All gear lines up to the given orders.

    Parameters
    ----------
    mesh_frequency_hz : float [Hz] or None
        Gear mesh frequency GMF = z₁·n₁/60.
    shaft_frequencies_hz : mapping name → [Hz]
        Shaft rotation frequencies, e.g. ``{"f1": 10.0, "f2": 7.8125}``.
    n_harmonics : int
        GMF harmonics k = 1 … n_harmonics [-].
    n_sidebands : int
        Sidebands k·GMF ± m·f, m = 1 … n_sidebands, for every shaft [-].
    n_shaft_harmonics : int
        Shaft harmonics m·f, m = 1 … n_shaft_harmonics [-].
    fmax_hz : float [Hz], optional
        Drop lines above this frequency.
    """
    shafts = dict(shaft_frequencies_hz or {})
    for name, fs in shafts.items():
        check_real(f"shaft_frequencies_hz[{name!r}]", fs, 0.0, lo_open=True, unit="Hz")
    lines: list[GearLine] = []
    for name, fsh in shafts.items():
        for m in range(1, n_shaft_harmonics + 1):
            lines.append(GearLine(m * fsh, f"{m}x{name}", 10 + m))
    if mesh_frequency_hz is not None:
        gmf = check_real("mesh_frequency_hz", mesh_frequency_hz, 0.0, lo_open=True, unit="Hz")
        for k in range(1, n_harmonics + 1):
            lines.append(GearLine(k * gmf, f"{k}xGMF", k))
            for name, fsh in shafts.items():
                for m in range(1, n_sidebands + 1):
                    for s, sign in ((+1, "+"), (-1, "-")):
                        fl = k * gmf + s * m * fsh
                        if fl > 0:
                            lines.append(GearLine(fl, f"{k}xGMF{sign}{m}x{name}", 20 + k + m))
    if fmax_hz is not None:
        lines = [ln for ln in lines if ln.frequency_hz <= fmax_hz]
    return lines


def label_frequency(frequency_hz: float, lines: Sequence[GearLine], tol_hz: float) -> str | None:
    """Label of the gear line nearest ``frequency_hz`` [Hz] within ``tol_hz`` [Hz], else None.

    Of candidates whose distances differ by less than a quarter of the tolerance the simplest one wins
    (a GMF harmonic before a shaft harmonic before a sideband).
    """
    cands = [(abs(ln.frequency_hz - frequency_hz), ln) for ln in lines
             if abs(ln.frequency_hz - frequency_hz) <= tol_hz]
    if not cands:
        return None
    d0 = min(d for d, _ in cands)
    near = [ln for d, ln in cands if d <= d0 + 0.25 * tol_hz]
    return min(near, key=lambda ln: (ln.complexity, abs(ln.frequency_hz - frequency_hz))).label


def label_peaks(peaks: Sequence[Peak], mesh_frequency_hz: float | None,
                shaft_frequencies_hz: Mapping[str, float] | None = None, *, tol_hz: float | None = None,
                df_hz: float | None = None, rel_tol: float = 0.0, **line_kw) -> list[Peak]:
    """Attach gear-line labels to ``peaks``.

    Parameters
    ----------
    peaks : sequence of Peak
    mesh_frequency_hz : float [Hz] or None
    shaft_frequencies_hz : mapping name → [Hz]
    tol_hz : float [Hz], optional
        Matching tolerance; default ``max(0.2·df_hz, rel_tol·f)`` (refined peak frequencies are good to a
        few hundredths of a bin at 20 dB SNR, so a fifth of a bin keeps e.g. a 40.8 Hz mode from being called
        4×10 Hz at Δf = 3.1 Hz), or 0.5 % of the smallest shaft frequency if no resolution is known.
    df_hz : float [Hz], optional
        Bin spacing of the spectrum the peaks come from.
    rel_tol : float [-]
        Relative tolerance (for measured speeds that are only roughly known).
    **line_kw
        Passed to :func:`gear_lines` (n_harmonics, n_sidebands, n_shaft_harmonics).
    """
    fmax = max((p.frequency_hz for p in peaks), default=0.0) * 1.01 + 1.0
    lines = gear_lines(mesh_frequency_hz, shaft_frequencies_hz, fmax_hz=fmax, **line_kw)
    fmin_shaft = min([*(shaft_frequencies_hz or {}).values(), mesh_frequency_hz or np.inf])
    out = []
    for p in peaks:
        if tol_hz is not None:
            tol = float(tol_hz)
        else:
            base = 0.2 * df_hz if df_hz is not None else 0.005 * fmin_shaft
            tol = max(base, rel_tol * p.frequency_hz)
        tol = min(tol, 0.45 * fmin_shaft)   # never wider than half the spacing of neighbouring sidebands
        out.append(Peak(p.frequency_hz, p.amplitude, p.phase_rad, label_frequency(p.frequency_hz, lines, tol),
                        p.bin))
    return out


# -------------------------------------------------------------------------------------------------- phase
def phase_at(x, fs_hz: float, frequency_hz: float, window: str = "hann", *, t0_s: float = 0.0) -> tuple[float, float]:
    """Amplitude [unit] and phase [rad] of the component at ``frequency_hz`` [Hz] (cosine convention).

    Windowed single-frequency DFT evaluated exactly at ``frequency_hz`` (no bin rounding), normalised by the
    window's gain. ``t0_s`` [s] is the time of the first sample; the phase φ is that of A cos(2πf t + φ) on
    the absolute time axis (t = 0, not the first sample). Accurate when other lines are several main-lobe
    widths away (Hann: > 2 bins of 1/T).
    """
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    f = check_real("frequency_hz", frequency_hz, 0.0, fs / 2, lo_open=True, unit="Hz")
    x = x - x.mean()
    w = _window(window, x.size)
    t = np.arange(x.size) / fs
    z = np.sum(w * x * np.exp(-2j * np.pi * f * t)) * 2.0 / np.sum(w)
    # the negative-frequency image leaks in as (A/2)e^{-iφ}·W(2f); remove it to first order
    img = np.sum(w * np.exp(-4j * np.pi * f * t)) / np.sum(w)
    z = (z - np.conj(z) * img) / (1.0 - abs(img) ** 2)
    ph = np.angle(z * np.exp(-2j * np.pi * f * t0_s))
    return float(abs(z)), float(ph)


# ----------------------------------------------------------------------------------- least-squares lines
#: cosine-sum windows w_n = Σ_m (−1)^m a_m cos(2π m n/N) (periodic), usable as least-squares weights: their
#: transforms have a closed form (Dirichlet kernels), so a line at any frequency is modelled exactly
LINE_FIT_WINDOWS = {"boxcar": (1.0,), "hann": (0.5, 0.5), "hamming": (0.54, 0.46),
                    "blackmanharris": (0.35875, 0.48829, 0.14128, 0.01168)}


def _dirichlet(d: np.ndarray, n: int) -> np.ndarray:
    """S(d) = Σ_{j<n} e^{−2πi d j/n} for real offsets ``d`` [bins] (accurate near integers)."""
    d = np.asarray(d, dtype=float)
    r = np.round(d)
    num = np.sin(np.pi * (d - r)) * np.where(np.mod(r, 2) == 0, 1.0, -1.0)      # sin(π d)
    q = d / n
    near = np.abs(q - np.round(q)) < 1e-12
    den = np.where(near, 1.0, np.sin(np.pi * q))
    ratio = np.where(near, n * np.cos(np.pi * d) / np.cos(np.pi * q), num / den)
    return ratio * np.exp(-1j * np.pi * d * (n - 1) / n)


class _WindowedRecord:
    """Windowed DFT of one record, from which lines at any frequencies are fitted by least squares.

    The model x_n = Σ_p b_p ((n − (N−1)/2)/N)^p + Σ_j (c_j e^{2πi ν_j n/N} + c.c.), ν_j = f_j N/fs, is fitted in
    the bins around the lines: X_k = Σ_j [c_j K(k − ν_j) + c̄_j K(k + ν_j)] + trend, with K the window's exact
    transform. Weighted least squares with the window as weight, so lines left out of the model (far away)
    leak in only through the window's side lobes.
    """

    def __init__(self, x: np.ndarray, fs_hz: float, t0_s: float, window: str, trend: int):
        if window not in LINE_FIT_WINDOWS:
            raise ParameterError("window", window, f"must be one of {', '.join(LINE_FIT_WINDOWS)} for a line fit")
        self.n, self.fs, self.t0 = x.size, fs_hz, t0_s
        self.coef = LINE_FIT_WINDOWS[window]
        self.window = window
        n = np.arange(self.n)
        self.w = w = sum((-1) ** m * a * np.cos(2 * np.pi * m * n / self.n) for m, a in enumerate(self.coef))
        self.sum_w = float(np.sum(w))
        self.X = scipy.fft.rfft(w * x)
        u = (n - 0.5 * (self.n - 1)) / self.n
        self.trend = np.array([scipy.fft.rfft(w * u ** p) for p in range(trend + 1)])
        # bins each side of a line used in the fit: the main lobe (±M bins for M cosine terms) and two more
        self.half = max(len(self.coef) - 1, 1) + 2
        # correlation of the noise in bins m apart (white noise in time): Σ w² e^{−2πi m n/N} / Σ w², |m| ≤ 2M
        g = scipy.fft.fft(w * w)
        self.lag_corr = {m: float(np.real(g[m % self.n]) / np.real(g[0])) for m in range(-2 * len(self.coef) + 2,
                                                                                  2 * len(self.coef) - 1)}

    @property
    def df(self) -> float:
        return self.fs / self.n

    def kernel(self, d) -> np.ndarray:
        """K(d) = Σ w_n e^{−2πi d n/N} at offsets ``d`` [bins].

        Every shifted kernel S(d + s) shares e^{−iπd(N−1)/N}·sin(πd) (times (−1)^s e^{−iπs(N−1)/N}), so only the
        denominators sin(π(d + s)/N) differ; entries at a removable singularity take the general formula.
        """
        d = np.asarray(d, dtype=float)
        n = self.n
        r = np.round(d)
        common = np.exp(-1j * np.pi * d * (n - 1) / n) * (np.sin(np.pi * (d - r)) * np.where(np.mod(r, 2) == 0, 1.0, -1.0))
        acc = np.zeros(d.shape, dtype=complex)
        singular = np.zeros(d.shape, dtype=bool)
        for m, a in enumerate(self.coef):
            for s in ((0,) if m == 0 else (-m, m)):
                weight = a if m == 0 else (-1) ** m * 0.5 * a
                q = (d + s) / n
                near = np.abs(q - np.round(q)) < 1e-9
                singular |= near
                acc += weight * (-1) ** s * np.exp(-1j * np.pi * s * (n - 1) / n) / np.where(near, 1.0, np.sin(np.pi * q))
        out = common * acc
        if singular.any():
            ds = d[singular]
            exact = self.coef[0] * _dirichlet(ds, n)
            for m, a in enumerate(self.coef[1:], start=1):
                exact = exact + (-1) ** m * 0.5 * a * (_dirichlet(ds - m, n) + _dirichlet(ds + m, n))
            out[singular] = exact
        return out

    def bins_near(self, freqs_hz, extra: int = 0) -> np.ndarray:
        """Bins within ``half + extra`` of any of ``freqs_hz`` and of DC (the trend)."""
        h = self.half + extra
        nb = self.X.size
        centre = np.round(np.asarray(freqs_hz, float) / self.df).astype(int)
        k = (centre[:, None] + np.arange(-h, h + 1)[None, :]).ravel()
        k = np.concatenate([k, np.arange(h + 1)])
        return np.unique(k[(k >= 0) & (k < nb)])

    def design(self, freqs_hz, bins) -> np.ndarray:
        """Real design matrix: rows Re/Im of ``bins``; columns trend terms, then (Re c_j, Im c_j)."""
        nu = np.asarray(freqs_hz, float) / self.df
        k = bins[:, None].astype(float)
        kp, km = self.kernel(k - nu[None, :]), self.kernel(k + nu[None, :])
        cols = np.empty((bins.size, self.trend.shape[0] + 2 * nu.size), dtype=complex)
        cols[:, :self.trend.shape[0]] = self.trend[:, bins].T
        cols[:, self.trend.shape[0]::2] = kp + km
        cols[:, self.trend.shape[0] + 1::2] = 1j * (kp - km)
        return np.vstack([cols.real, cols.imag])

    def data(self, bins) -> np.ndarray:
        return np.concatenate([self.X[bins].real, self.X[bins].imag])

    def solve(self, freqs_hz, bins=None, gap_bins: int | None = None) -> "_Solution":
        """Least squares over ``bins`` (default: those near the lines) by block Gauss–Seidel.

        Lines are grouped into clusters separated by more than ``gap_bins`` (default 2·half + 8); each
        cluster is solved over all rows, iterating until the fitted model changes by < 1e-13 of the
        data (one sweep when there is one cluster; a few more for far clusters, whose coupling is the
        window's side lobe at their distance). This equals the joint least-squares solution.
        """
        f = np.asarray(freqs_hz, float)
        bins = self.bins_near(f) if bins is None else bins
        A = self.design(f, bins)
        y = self.data(bins)
        nt = self.trend.shape[0]
        gap = (2 * self.half + 8) if gap_bins is None else gap_bins
        blocks, cur, last = [], list(range(nt)), 0.0
        for j in np.argsort(f, kind="stable"):
            nu = f[j] / self.df
            if cur and nu - last > gap:
                blocks.append(cur)
                cur = []
            cur += [nt + 2 * j, nt + 2 * j + 1]
            last = nu
        blocks.append(cur)
        fac = []
        for cols in blocks:      # normal equations of the unit-norm columns (variance inflation ≤ vif_max)
            Ac = A[:, cols]
            norms = np.linalg.norm(Ac, axis=0)
            norms[norms == 0] = 1.0
            An = Ac / norms
            fac.append((cols, An, np.linalg.inv(An.T @ An), norms))
        theta = np.zeros(A.shape[1])
        r = y.copy()
        scale = max(float(np.linalg.norm(y)), 1e-300)
        for _ in range(100):
            change = 0.0
            for cols, An, Ginv, norms in fac:
                d = Ginv @ (An.T @ r)
                theta[cols] += d / norms
                dm = An @ d
                r -= dm
                change = max(change, float(np.linalg.norm(dm)))
            if change <= 1e-13 * scale or len(fac) == 1:
                break
        return _Solution(f, bins, theta, fac, float(r @ r), nt)

    def model(self, sol: "_Solution") -> np.ndarray:
        """The fitted trend and lines on the samples n = 0 … N−1 [unit]."""
        n = np.arange(self.n)
        u = (n - 0.5 * (self.n - 1)) / self.n
        out = np.polyval(sol.theta[:sol.nt][::-1], u)
        c = sol.theta[sol.nt::2] + 1j * sol.theta[sol.nt + 1::2]
        nu = sol.freqs / self.df
        arg = 2 * np.pi * n / self.n
        for s in range(0, nu.size, 32):
            out += np.cos(np.outer(arg, nu[s:s + 32]) + np.angle(c[s:s + 32])) @ (2.0 * np.abs(c[s:s + 32]))
        return out

    def residual(self, y: np.ndarray, sol: "_Solution") -> np.ndarray:
        """Windowed DFT of the record ``y`` minus the fitted trend and lines."""
        return scipy.fft.rfft(self.w * (y - self.model(sol)))

    def noise_power(self, spectrum: np.ndarray, freq_hz: float, busy: np.ndarray, span: int = 40,
                    min_bins: int = 40) -> float:
        """E|X_k|² of the noise near ``freq_hz`` [Hz] in the windowed DFT ``spectrum`` (of the residual): the
        median |X_k|²/ln 2 over the bins within ±``span`` that no fitted line (``busy`` bins) occupies, widened
        until ``min_bins`` such bins are found (the median of 40 exponential powers scatters by ≈ 20 %, ±10 %
        in amplitude)."""
        nb = spectrum.size
        k0 = int(round(freq_hz / self.df))
        free = np.ones(nb, dtype=bool)
        free[busy] = False
        free[0] = False
        while True:
            lo, hi = max(0, k0 - span), min(nb, k0 + span + 1)
            sel = np.flatnonzero(free[lo:hi]) + lo
            if sel.size >= min_bins or (lo == 0 and hi == nb):
                break
            span *= 2
        if sel.size == 0:
            return math.nan
        return float(np.median(np.abs(spectrum[sel]) ** 2) / math.log(2.0))

    def noise_cov(self, bins) -> scipy.sparse.csr_matrix:
        """Covariance of the real-stacked noise (Re, Im of ``bins``) for unit E|X_k|² (white noise in time)."""
        nb = bins.size
        rows, cols, vals = [], [], []
        for m, c in self.lag_corr.items():
            j = np.searchsorted(bins, bins - m)
            ok = (j < nb) & (bins[np.minimum(j, nb - 1)] == bins - m)
            rows.append(np.flatnonzero(ok))
            cols.append(j[ok])
            vals.append(np.full(int(ok.sum()), 0.5 * c))
        r, c, v = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
        # Re/Re and Im/Im blocks carry ½ Re Γ; the correlations are real (symmetric window): no Re/Im block
        return scipy.sparse.csr_matrix((np.concatenate([v, v]), (np.concatenate([r, r + nb]),
                                                                 np.concatenate([c, c + nb]))),
                                       shape=(2 * nb, 2 * nb))


@dataclass(frozen=True, eq=False)
class _Solution:
    """Least-squares solution of :meth:`_WindowedRecord.solve`: θ = trend terms, then (Re c_j, Im c_j)."""

    freqs: np.ndarray
    bins: np.ndarray
    theta: np.ndarray
    blocks: list          # (columns, unit-norm design columns, inverse Gram matrix, column norms) per cluster
    rss: float
    nt: int

    def vif(self) -> np.ndarray:
        """Variance inflation of each line (the larger of its two columns), within its cluster."""
        out = np.ones(self.freqs.size)
        for cols, _, Ginv, _ in self.blocks:
            for c, vc in zip(cols, np.diag(Ginv)):
                if c >= self.nt:
                    j = (c - self.nt) // 2
                    out[j] = max(out[j], vc) if (c - self.nt) % 2 else vc
        return out

    def variances(self, cov) -> np.ndarray:
        """diag(Cov θ) for noise of covariance ``cov`` (sparse, real-stacked bins), per cluster."""
        out = np.zeros(self.theta.size)
        for cols, An, Ginv, norms in self.blocks:
            Pt = An @ Ginv                                    # Pᵀ of θ = P y
            out[cols] = np.einsum("ij,ij->j", cov @ Pt, Pt) / norms ** 2
        return out


#: a line counts as one when it stands this far above its local noise floor [dB]: a bin of Gaussian noise
#: alone exceeds k times its RMS with probability exp(−k²), for 10 dB (k = 3.16) 5e-5, so that a table of a
#: few hundred expected lines shows a false one in < 2 % of the records (6 dB would show ≈ 4)
FLOOR_MARGIN_DB = 10.0


@dataclass(frozen=True, eq=False)
class LineFit:
    """Lines fitted together by least squares (:func:`fit_lines`).

    Attributes
    ----------
    frequency_hz : ndarray [Hz]
        The fitted frequencies.
    amplitude : ndarray [unit of the signal]
        A of A cos(2πf t + φ); NaN for a line that could not be fitted apart from a neighbour.
    phase_rad : ndarray [rad]
        φ on the absolute time axis (t = 0, not the first sample); NaN where ``amplitude`` is.
    std_error : ndarray [unit]
        Standard error of ``amplitude`` from the noise near the line (white-noise model, local level).
    noise_floor : ndarray [unit]
        RMS amplitude a bin of noise reads near the line in the amplitude spectrum with the same window.
    resolved : ndarray of bool
        False where a neighbour is closer than ``min_separation_bins`` (or the fit is ill-conditioned): the
        line with the lower priority reads NaN, the one kept holds the pair's joint amplitude.
    labels : tuple of (str or None)
    mean : float [unit]
        Mean of the signal over the window (trend at the window centre).
    t_start_s, window_s : float [s]
        First sample time and length N/fs of the analysed window.
    notes : tuple of str
        One line per unresolved pair.
    residual : Spectrum
        Amplitude spectrum (same window) of the signal minus the fitted lines and trend: what the lines do not
        explain.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    phase_rad: np.ndarray
    std_error: np.ndarray
    noise_floor: np.ndarray
    resolved: np.ndarray
    labels: tuple
    mean: float
    t_start_s: float
    window_s: float
    window: str
    notes: tuple = ()
    residual: "Spectrum" = field(default=None, repr=False)

    @property
    def df_hz(self) -> float:
        """Resolution 1/T of the window [Hz]."""
        return 1.0 / self.window_s

    @property
    def snr_db(self) -> np.ndarray:
        """20·log10(amplitude / noise_floor) [dB]."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 20.0 * np.log10(self.amplitude / self.noise_floor)

    def complex_amplitude(self) -> np.ndarray:
        """A e^{iφ} per line [unit]."""
        return self.amplitude * np.exp(1j * self.phase_rad)

    def index(self, label: str) -> int:
        try:
            return self.labels.index(label)
        except ValueError:
            raise ParameterError("label", label, f"is not a fitted line; fitted: {', '.join(map(str, self.labels[:20]))}"
                                 ) from None

    def amplitude_of(self, label: str) -> float:
        """Amplitude of the line labelled ``label`` [unit] (NaN if unresolved)."""
        return float(self.amplitude[self.index(label)])

    def rows(self, *, floor_margin_db: float = FLOOR_MARGIN_DB) -> list[dict]:
        """One dict per line: ``frequency_hz``, ``amplitude``, ``phase_rad``, ``label``, ``snr_db``,
        ``noise_floor``, ``std_error``, ``below_floor`` (snr_db < ``floor_margin_db`` [dB]: not told apart from
        noise, see :data:`FLOOR_MARGIN_DB`), ``resolved``."""
        snr = self.snr_db
        return [{"frequency_hz": float(f), "amplitude": float(a), "phase_rad": float(p), "label": lab,
                 "snr_db": float(s), "noise_floor": float(nf), "std_error": float(se),
                 "below_floor": bool(not s >= floor_margin_db), "resolved": bool(r)}
                for f, a, p, lab, s, nf, se, r in zip(self.frequency_hz, self.amplitude, self.phase_rad,
                                                      self.labels, snr, self.noise_floor, self.std_error,
                                                      self.resolved)]


def _uniform_record(t, x, t_start_s):
    """(steady samples, fs [Hz], time of the first kept sample [s]) from a uniform ascending time grid."""
    t = np.asarray(t, dtype=float)
    x = _as_signal(x)
    if t.shape != x.shape:
        raise ParameterError("t", f"array of shape {t.shape}", f"must match x {x.shape}")
    dt = np.diff(t)
    step = (t[-1] - t[0]) / (t.size - 1)
    if not step > 0 or np.max(np.abs(dt - step)) > 1e-3 * step:
        raise ParameterError("t", "time grid", "must be uniform and increasing (steps within 0.1 % of the mean)")
    fs = 1.0 / step
    ts = float(t[0]) if t_start_s is None else t_start_s
    y = steady_window(x, fs, ts, t0_s=float(t[0]))
    return y, fs, float(t[0]) + (x.size - y.size) / fs


def _line_frequencies(lines, labels):
    """(frequencies [Hz], labels, priority order) from floats or :class:`GearLine` objects."""
    items = list(lines)
    freqs = np.array([ln.frequency_hz if isinstance(ln, GearLine) else ln for ln in items], dtype=float)
    if labels is None:
        labels = tuple(ln.label if isinstance(ln, GearLine) else None for ln in items)
    else:
        labels = tuple(labels)
        if len(labels) != freqs.size:
            raise ParameterError("labels", f"{len(labels)} labels", f"must be one per line ({freqs.size})")
    prio = [ln.complexity if isinstance(ln, GearLine) else 0 for ln in items]
    order = sorted(range(freqs.size), key=lambda i: prio[i])     # stable: input order within a complexity
    return freqs, labels, order


def _select_lines(rec: _WindowedRecord, freqs: np.ndarray, names: list, order: list, sep: float, vmax: float):
    """Which lines can be fitted apart → (kept indices, resolved flags, notes, solution of the kept ones).

    In ``order`` of priority: a line closer than ``sep`` bins to one already kept is not fitted (both are
    flagged unresolved; the same frequency under two names is fitted once); then, while a kept line's variance
    inflation exceeds ``vmax``, the lowest-priority such line is dropped.
    """
    df = rec.df
    resolved = np.ones(freqs.size, dtype=bool)
    keep: list[int] = []
    notes: list[str] = []
    for i in order:       # lines too close to one already taken
        near = [j for j in keep if abs(freqs[i] - freqs[j]) < sep * df]
        if not near:
            keep.append(i)
            continue
        j = near[0]
        resolved[i] = False
        if abs(freqs[i] - freqs[j]) <= 1e-9 * max(freqs[j], df):   # the same frequency under two names
            notes.append(f"{names[i]} is the same frequency as {names[j]}: fitted once, as {names[j]}")
            continue
        resolved[j] = False
        notes.append(f"{names[i]} ({freqs[i]:.6g} Hz) and {names[j]} ({freqs[j]:.6g} Hz) are "
                     f"{abs(freqs[i] - freqs[j]):.3g} Hz apart, closer than {sep:g}/T = {sep * df:.3g} Hz: fitted "
                     f"as one line ({names[j]}); a window of ≥ {sep / abs(freqs[i] - freqs[j]):.3g} s separates them")
    while True:          # conditioning: drop the lowest-priority line whose variance inflation is too large
        sol = rec.solve(freqs[keep])
        vif = sol.vif()
        over = [keep[j] for j in np.flatnonzero(vif > vmax)]
        if not over:
            break
        i = max(over, key=order.index)
        v_i = vif[keep.index(i)]
        keep.remove(i)
        resolved[i] = False
        others = [j for j in keep if abs(freqs[j] - freqs[i]) < 3 * df]
        j = min(others, key=lambda jj: abs(freqs[jj] - freqs[i])) if others else None
        if j is not None:
            resolved[j] = False
        partner = f"{names[j]} ({freqs[j]:.6g} Hz)" if j is not None else "the mean and trend (too close to 0 Hz)"
        notes.append(f"{names[i]} ({freqs[i]:.6g} Hz) cannot be fitted apart from {partner} in a {rec.n / rec.fs:.4g} s "
                     f"window (variance inflation {v_i:.3g} > {vmax:g}): not fitted")
        if not keep:
            raise ParameterError("lines", names[i], f"cannot be fitted in a {rec.n / rec.fs:.4g} s window: {notes[-1]}")
    return keep, resolved, notes, sol


def fit_lines(t, x, lines, *, t_start_s: float | None = None, labels: Sequence[str] | None = None,
              window: str = "hann", trend: int = 1, min_separation_bins: float = 1.0,
              vif_max: float = 10.0) -> LineFit:
    """Amplitudes and phases of all ``lines`` at once, by one least-squares fit (no leakage between them).

    A single-frequency reading (a DFT over whole periods of *that* line, or a windowed spectrum) lets every
    other line leak in by the window's transform at their distance: 6850 N at 250 Hz reads 389/400 N at
    250 ∓ 7.8125 Hz in a rectangular 0.698 s window. Fitting all expected lines together removes that bias
    for the lines in the model; lines left out leak in only through the weighting window's side lobes (Hann:
    ∝ 1/d³ at d bins).

    Parameters
    ----------
    t : array [s]
        Uniform, increasing sample times.
    x : array [unit]
        Signal.
    lines : sequence of float [Hz] or of :class:`GearLine`
        Frequencies to fit, in (0, fs/2). GearLines give labels and the priority of a close pair (the
        simpler line is kept); floats keep their order of priority.
    t_start_s : float [s], optional
        Start of the analysed window (default: the first sample).
    labels : sequence of str, optional
        Names of the lines (default: the GearLine labels, else None).
    window : {"hann", "boxcar", "hamming", "blackmanharris"}
        Least-squares weight (exact cosine-sum transform). Hann: far lines and transients outside the model
        leak in by its side lobes only.
    trend : int
        Degree of the polynomial trend fitted with the lines (0: the mean, 1: mean and drift) [-].
    min_separation_bins : float [bins of 1/T]
        Lines closer than this are not fitted apart (the fit would amplify noise and model error).
    vif_max : float [-]
        Largest variance inflation of a line's estimate (conditioning with all other lines and the trend);
        the lowest-priority line beyond it is not fitted.

    Returns
    -------
    LineFit
    """
    y, fs, t_first = _uniform_record(t, x, t_start_s)
    trend = check_int("trend", trend, 0, 3)
    sep = check_real("min_separation_bins", min_separation_bins, 0.0)
    vmax = check_real("vif_max", vif_max, 1.0, lo_open=True)
    freqs, labels, order = _line_frequencies(lines, labels)
    if freqs.size == 0:
        raise ParameterError("lines", "[]", "must hold at least one frequency")
    bad = [f for f in freqs if not (np.isfinite(f) and 0.0 < f < fs / 2)]
    if bad:
        raise ParameterError("lines", bad[0], f"must be frequencies in (0, {fs / 2:g}) Hz (below Nyquist)")
    rec = _WindowedRecord(y, fs, t_first, window, trend)
    names = [lab if lab is not None else f"{f:.6g} Hz" for f, lab in zip(freqs, labels)]
    keep, resolved, notes, sol = _select_lines(rec, freqs, names, order, sep, vmax)
    nt = sol.nt
    c = sol.theta[nt::2] + 1j * sol.theta[nt + 1::2]                 # complex amplitude at the first sample
    amp = np.full(freqs.size, np.nan)
    ph = np.full(freqs.size, np.nan)
    se = np.full(freqs.size, np.nan)
    floor = np.full(freqs.size, np.nan)
    amp[keep] = 2.0 * np.abs(c)
    ph[keep] = np.angle(c * np.exp(-2j * np.pi * freqs[keep] * t_first))
    # the residual's spectrum gives the local noise (lines removed); standard errors Cov θ = σ² P Ĉ Pᵀ with the
    # noise correlation Ĉ of the window and the local noise power σ² of each line
    resid = rec.residual(y, sol)
    var = sol.variances(rec.noise_cov(sol.bins))
    for i in range(freqs.size):
        s2 = rec.noise_power(resid, freqs[i], sol.bins)
        floor[i] = 2.0 * math.sqrt(s2) / rec.sum_w
        if i in keep:
            jj = keep.index(i)
            se[i] = math.sqrt(2.0 * s2 * (var[nt + 2 * jj] + var[nt + 2 * jj + 1]))
    res_spec = Spectrum(scipy.fft.rfftfreq(rec.n, 1.0 / fs), _one_sided_amplitude(resid, rec.w), np.angle(resid),
                        window, fs, rec.n, resid, rec.w)
    return LineFit(freqs, amp, ph, se, floor, resolved, labels, float(sol.theta[0]), t_first, rec.n / fs, window,
                   tuple(notes), res_spec)


def fit_gear_lines(t, x, mesh_frequency_hz: float | None, shaft_frequencies_hz: Mapping[str, float] | None = None,
                   *, fmax_hz: float | None = None, extra_lines: Sequence[GearLine] = (), t_start_s: float | None = None,
                   n_harmonics: int | None = None, n_sidebands: int = 3, n_shaft_harmonics: int = 6,
                   other_lines: int = 0, **fit_kw) -> LineFit:
    """:func:`fit_lines` of every gear line (:func:`gear_lines`) up to ``fmax_hz`` [Hz].

    With ``other_lines`` > 0, the largest lines of the residual that stand above the noise
    (:func:`significant_peaks`; e.g. a structural mode rung by the start-up) are added to the model — at most
    that many, each labelled by its frequency (``"41.27Hz"``) — and the fit is repeated, so that they do not
    leak into the gear lines beside them.

    Parameters
    ----------
    t, x : arrays [s], [unit]
    mesh_frequency_hz : float [Hz] or None
    shaft_frequencies_hz : mapping name → [Hz]
    fmax_hz : float [Hz], optional
        Highest line (default: just below Nyquist).
    extra_lines : sequence of GearLine
        Further lines to fit with them (e.g. a structural mode, ``GearLine(26.91, "26.91Hz", 99)``).
    t_start_s : float [s], optional
    n_harmonics, n_sidebands, n_shaft_harmonics : int
        As :func:`gear_lines` (default harmonics: all up to ``fmax_hz``).
    **fit_kw
        ``window``, ``trend``, ``min_separation_bins``, ``vif_max`` of :func:`fit_lines`.
    """
    tt = np.asarray(t, dtype=float)
    nyq = 0.5 * (tt.size - 1) / (tt[-1] - tt[0]) if tt.size > 1 else 0.0
    top = 0.999 * nyq if fmax_hz is None else min(check_real("fmax_hz", fmax_hz, 0.0, lo_open=True, unit="Hz"),
                                                  0.999 * nyq)
    if n_harmonics is None:
        n_harmonics = max(1, int(top // mesh_frequency_hz)) if mesh_frequency_hz else 0
    gl = gear_lines(mesh_frequency_hz, shaft_frequencies_hz, n_harmonics=n_harmonics, n_sidebands=n_sidebands,
                    n_shaft_harmonics=n_shaft_harmonics, fmax_hz=top)
    fit = fit_lines(tt, x, [*gl, *extra_lines], t_start_s=t_start_s, **fit_kw)
    n_other = check_int("other_lines", other_lines, 0)
    if n_other:
        known = fit.frequency_hz
        found = sorted(significant_peaks(fit.residual, n_peaks=4 * n_other, fmax_hz=top), key=lambda p: -p.amplitude)
        new = [GearLine(p.frequency_hz, f"{p.frequency_hz:.4g}Hz", 99) for p in found
               if np.min(np.abs(known - p.frequency_hz)) >= fit.df_hz and p.frequency_hz >= fit.df_hz][:n_other]
        if new:
            fit = fit_lines(tt, x, [*gl, *extra_lines, *new], t_start_s=t_start_s, **fit_kw)
    return fit


@dataclass(frozen=True)
class SpeedEstimate:
    """Running speed found in a record (:func:`estimate_speed`).

    Attributes
    ----------
    ratio : float [-]
        Estimated over nominal speed (1.0 if no gear line was found).
    ratio_std : float [-]
        Standard error of ``ratio`` (white-noise model with the local noise level of each line).
    mesh_frequency_hz : float [Hz]
        GMF at the estimated speed.
    shaft_frequencies_hz : dict name → [Hz]
        Shaft frequencies at the estimated speed.
    found : bool
        A gear line stands ≥ :data:`FLOOR_MARGIN_DB` above its noise floor at the estimate (else the nominal
        speed is kept).
    drift : float [-]
        Speed of the second half of the record over the first, minus 1 (NaN for too short a record).
    drift_std : float [-]
        Its standard error.
    n_lines : int
        Lines that carry the estimate (≥ 10 dB above their noise floor).
    notes : tuple of str
    """

    ratio: float
    ratio_std: float
    mesh_frequency_hz: float
    shaft_frequencies_hz: dict
    found: bool
    drift: float
    drift_std: float
    n_lines: int
    notes: tuple = ()


def _speed_ratio(rec: _WindowedRecord, y: np.ndarray, base: np.ndarray, r_lo: float, r_hi: float):
    """Best speed ratio of the lines ``base`` [Hz at nominal speed] in [r_lo, r_hi] → (ratio, standard error,
    frequencies [Hz, nominal speed] of the lines that carry it, their largest SNR [dB]).

    1. the summed power Σ|X(r·f)|² of a 4× zero-padded spectrum on a grid of 1/8 bin at the highest line;
    2. the lines standing ≥ 10 dB above their local noise there (lines of noise only add local minima);
    3. the least-squares residual of those lines (fixed bins) on a grid of ¼ bin at the highest of them over
       ±½ bin of the strongest, then Brent's method: a small fraction of a bin;
    4. the standard error from the linearisation (Gauss–Newton sandwich with the window's noise correlation and
       each line's local noise power).
    """
    pad = 4
    P = np.abs(scipy.fft.rfft(rec.w * (y - y.mean()), n=pad * rec.n)) ** 2
    fp = np.arange(P.size) * rec.df / pad
    grid = np.arange(r_lo, r_hi, 0.125 * rec.df / base.max())
    score = np.zeros(grid.size)
    for s in range(0, grid.size, 256):
        score[s:s + 256] = np.interp(np.outer(grid[s:s + 256], base), fp, P).sum(axis=1)
    r0 = float(grid[int(np.argmax(score))])
    order = sorted(range(base.size), key=lambda i: -np.interp(r0 * base[i], fp, P))   # strongest first
    keep, _, _, sol = _select_lines(rec, r0 * base, [f"{f:.6g} Hz" for f in base], order, 1.0, 10.0)
    resid = rec.residual(y, sol)
    c = sol.theta[sol.nt::2] + 1j * sol.theta[sol.nt + 1::2]
    snr = np.array([20 * np.log10(max(2 * abs(cj), 1e-300) / (2 * math.sqrt(rec.noise_power(resid, r0 * base[i], sol.bins))
                                                                / rec.sum_w)) for cj, i in zip(c, keep)])
    best = float(np.max(snr))
    strong = [i for i, sn in zip(keep, snr) if sn >= 10.0] or [keep[int(np.argmax(snr))]]
    fk = base[sorted(strong)]
    f_first = base[keep[int(np.argmax(snr))]]
    bins = rec.bins_near(r0 * fk, extra=2)

    def rss(r):
        return rec.solve(r * fk, bins).rss
    step = 0.25 * rec.df / fk.max()
    half = 0.5 * rec.df / f_first
    g2 = np.arange(max(r_lo, r0 - half), min(r_hi, r0 + half) + 0.5 * step, step)
    j = int(np.argmin([rss(r) for r in g2]))
    lo, hi = g2[max(j - 1, 0)], g2[min(j + 1, g2.size - 1)]
    r = float(scipy.optimize.minimize_scalar(rss, bounds=(lo, hi), method="bounded",
                                             options={"xatol": 1e-4 * step}).x) if hi > lo else float(g2[j])
    # standard error: δr = gᵀe / gᵀg with g = (I − H) ∂(Aθ)/∂r and e the noise (covariance D^½ Ĉ D^½)
    sol = rec.solve(r * fk, bins)
    h = 1e-3 * step
    g = (rec.design((r + h) * fk, bins) - rec.design((r - h) * fk, bins)) @ sol.theta / (2 * h)
    A = rec.design(r * fk, bins)
    g -= A @ np.linalg.lstsq(A, g, rcond=None)[0]
    resid = rec.residual(y, sol)
    near = np.argmin(np.abs(bins[:, None] - (r * fk / rec.df)[None, :]), axis=1)
    s2 = np.array([rec.noise_power(resid, r * f, bins) for f in fk])[near]
    d = np.sqrt(np.concatenate([s2, s2]))
    gg = float(g @ g)
    var = float((d * g) @ (rec.noise_cov(bins) @ (d * g))) / gg ** 2 if gg > 0 else math.nan
    return r, math.sqrt(var), fk, best


def estimate_speed(t, x, mesh_frequency_hz: float, shaft_frequencies_hz: Mapping[str, float] | None = None, *,
                   rel_band: float = 0.02, t_start_s: float | None = None, fmax_hz: float | None = None,
                   n_sidebands: int = 1, n_shaft_harmonics: int = 3) -> SpeedEstimate:
    """The running speed of a record from its gear lines, near a nominal speed.

    Every gear line (:func:`gear_lines`: GMF harmonics up to ``fmax_hz``, their first sidebands, shaft
    harmonics) scales with the speed; the ratio r = actual/nominal is searched within ±``rel_band`` on the
    summed line power, then refined to the ratio whose lines fit the record best (least squares, a small
    fraction of a bin at the highest harmonic). The record is assumed at one speed: the halves of the record
    are estimated apart too, and a difference beyond their uncertainty is reported as ``drift``.

    Parameters
    ----------
    t, x : arrays [s], [unit]
        Uniform sample times and signal.
    mesh_frequency_hz : float [Hz]
        GMF at the nominal speed.
    shaft_frequencies_hz : mapping name → [Hz], optional
        Shaft frequencies at the nominal speed.
    rel_band : float [-]
        Search band (0.02: ±2 % of nominal), in (0, 0.5].
    t_start_s : float [s], optional
        Start of the analysed window.
    fmax_hz : float [Hz], optional
        Highest line used (default: Nyquist).
    n_sidebands, n_shaft_harmonics : int
        Sidebands per GMF harmonic and shaft harmonics used [-].
    """
    y, fs, t_first = _uniform_record(t, x, t_start_s)
    gmf = check_real("mesh_frequency_hz", mesh_frequency_hz, 0.0, fs / 2, lo_open=True, hi_open=True, unit="Hz")
    band = check_real("rel_band", rel_band, 0.0, 0.5, lo_open=True)
    shafts = dict(shaft_frequencies_hz or {})
    top = 0.999 * fs / 2 / (1 + band) if fmax_hz is None else \
        min(check_real("fmax_hz", fmax_hz, 0.0, lo_open=True, unit="Hz"), 0.999 * fs / 2 / (1 + band))
    lines = gear_lines(gmf, shafts, n_harmonics=max(1, int(top // gmf)), n_sidebands=n_sidebands,
                       n_shaft_harmonics=n_shaft_harmonics, fmax_hz=top)
    base = np.array(sorted({ln.frequency_hz for ln in lines}))
    base = base[base * (1 - band) * y.size / fs >= 2.0]       # lines within 2 bins of DC say nothing here
    notes = []
    rec = _WindowedRecord(y, fs, t_first, "hann", 1)
    r, r_std, used, best = _speed_ratio(rec, y, base, 1 - band, 1 + band)
    found = best >= FLOOR_MARGIN_DB
    if not found:
        notes.append(f"no gear line stands {FLOOR_MARGIN_DB:g} dB above the noise within ±{100 * band:g} % of the nominal speed: "
                     "the nominal speed is kept")
        r, r_std = 1.0, math.nan
    drift = drift_std = math.nan
    half = y.size // 2
    if found and half / fs * used.min() >= 20:           # ≥ 20 periods of the lowest line used per half
        parts = []
        for seg, t_seg in ((y[:half], t_first), (y[half:2 * half], t_first + half / fs)):
            rh = _WindowedRecord(seg, fs, t_seg, "hann", 1)
            width = 2.0 * rh.df / used.max()
            parts.append(_speed_ratio(rh, seg, used, r - width, r + width))
        drift = parts[1][0] / parts[0][0] - 1.0
        drift_std = math.hypot(parts[0][1], parts[1][1])
        if abs(drift) > max(4 * drift_std, 1e-6):
            notes.append(f"the speed differs by {100 * drift:+.3g} % between the halves of the record "
                         f"(±{100 * drift_std:.2g} %): the lines are smeared; an order spectrum (resampled to shaft "
                         "angle) reads them better")
    return SpeedEstimate(r, r_std, gmf * r, {k: v * r for k, v in shafts.items()}, found, drift, drift_std,
                         int(used.size), tuple(notes))


def line_component(t, x, frequency_hz: float, t_start_s: float = 0.0, *, lines=None) -> complex:
    """Complex amplitude Z = A e^{iφ} of the line A cos(2πf t + φ) in ``x(t)`` [unit of x], φ on the time axis
    of ``t``.

    The line is fitted together with the other lines of the window (:func:`fit_lines`: Hann-weighted least
    squares with mean and drift), so neighbours do not leak into it.

    Parameters
    ----------
    t : array [s]
        Uniform, increasing sample times.
    x : array [unit]
    frequency_hz : float [Hz]
    t_start_s : float [s]
        Start of the analysed window.
    lines : sequence of float [Hz] or GearLine, optional
        The other lines present (e.g. :func:`gear_lines`); default: the spectral lines of the window itself
        (peaks within 60 dB of the largest, refined between bins).

    Raises
    ------
    ParameterError
        The window holds less than one period of ``frequency_hz``, or a given line is closer than 1/T.
    """
    y, fs, t_first = _uniform_record(t, x, t_start_s)
    f = check_real("frequency_hz", frequency_hz, 0.0, fs / 2, lo_open=True, hi_open=True, unit="Hz")
    T = y.size / fs
    if f * T < 1.0:
        raise ParameterError("frequency_hz", f, f"the window after t_start_s = {t_start_s:g} s ({T:.4g} s) holds no "
                                                f"whole period; it needs ≥ {1 / f:.4g} s")
    if lines is None:
        spec = amplitude_spectrum(y, fs)
        others = [p.frequency_hz for p in find_peaks(spec, n_peaks=60, threshold_db=60.0)
                  if abs(p.frequency_hz - f) >= 1.0 / T and 1.0 / T <= p.frequency_hz < 0.999 * fs / 2]
    else:
        others = [ln.frequency_hz if isinstance(ln, GearLine) else float(ln) for ln in lines]
        others = [g for g in others if abs(g - f) > 1e-9 * f]
    tt = t_first + np.arange(y.size) / fs
    fit = fit_lines(tt, y, [f, *others])
    if not fit.resolved[0] and lines is not None:
        raise ParameterError("frequency_hz", f, f"cannot be read apart from the given lines: {fit.notes[0]}")
    if np.isnan(fit.amplitude[0]):
        raise ParameterError("frequency_hz", f, f"cannot be fitted in this window: {fit.notes[0]}")
    return complex(fit.complex_amplitude()[0])


def cross_phase(x, y, fs_hz: float, frequency_hz: float, window: str = "hann") -> float:
    """Phase of ``y`` relative to ``x`` at ``frequency_hz`` [Hz] → [rad] in (−π, π].

    φ_y − φ_x of the two components A cos(2πft + φ): e.g. ≈ ±π for the low-frequency fluctuation of the
    left and right helix of a herringbone gear that rock in opposition.
    """
    _, px = phase_at(x, fs_hz, frequency_hz, window)
    _, py = phase_at(y, fs_hz, frequency_hz, window)
    d = float(np.angle(np.exp(1j * (py - px))))
    return np.pi if np.isclose(d, -np.pi) else d


# -------------------------------------------------------------------------------------- orders and run-up
def order_axis(frequency_hz, shaft_frequency_hz: float) -> np.ndarray:
    """Orders of a shaft: frequency [Hz] / shaft rotation frequency [Hz] → [-]."""
    fsh = check_real("shaft_frequency_hz", shaft_frequency_hz, 0.0, lo_open=True, unit="Hz")
    return np.asarray(frequency_hz, dtype=float) / fsh


@dataclass(frozen=True, eq=False)
class Waterfall:
    """Short-time amplitude spectra (STFT) of a run-up or run-down.

    Attributes
    ----------
    time_s : ndarray [s]
        Centre time of every slice.
    frequency_hz : ndarray [Hz]
        Bin frequencies of a slice.
    amplitude : ndarray [unit], shape (n_slices, n_bins)
        Window-corrected amplitude spectra (a sine of amplitude A reads A on its bin).
    shaft_hz : ndarray [Hz] or None
        Mean reference-shaft frequency in each slice (if a speed signal was given).
    window : str
    """

    time_s: np.ndarray
    frequency_hz: np.ndarray
    amplitude: np.ndarray
    shaft_hz: np.ndarray | None
    window: str
    _w: np.ndarray = field(repr=False, default=None)

    @property
    def df_hz(self) -> float:
        return float(self.frequency_hz[1] - self.frequency_hz[0])

    def figure(self, *, db: bool = True, orders: bool = False, fmax_hz: float | None = None, ax=None):
        """Colour map of the waterfall (time vs frequency, or vs order with ``shaft_hz``) → matplotlib Figure.

        ``fmax_hz`` [Hz] limits the axis (in orders: fmax_hz / the lowest slice speed).
        """
        import matplotlib.pyplot as plt
        fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4.5))
        a = 20 * np.log10(np.maximum(self.amplitude, 1e-300)) if db else self.amplitude
        if db:
            top = np.max(a)
            a = np.maximum(a, top - 80)
        if orders and self.shaft_hz is not None:
            # resample every slice onto one order grid (as fine as the finest slice's bins)
            omax = (fmax_hz or self.frequency_hz[-1]) / np.min(self.shaft_hz)
            do = self.df_hz / np.max(self.shaft_hz)
            og = np.arange(0.0, omax + do, do)
            ao = np.array([np.interp(og, self.frequency_hz / sh, row, right=np.nan)
                           for sh, row in zip(self.shaft_hz, a)])
            m = ax.pcolormesh(og, self.time_s, ao, shading="nearest")
            ax.set_xlabel("order [-]")
            ax.set_xlim(0, omax)
        else:
            m = ax.pcolormesh(self.frequency_hz, self.time_s, a, shading="nearest")
            ax.set_xlabel("frequency [Hz]")
            ax.set_xlim(0, fmax_hz or self.frequency_hz[-1])
        ax.set_ylabel("time [s]")
        fig.colorbar(m, ax=ax, label="amplitude [dB]" if db else "amplitude")
        return fig


def waterfall(x, fs_hz: float, *, segment_s: float, overlap: float = 0.75, window: str = "hann",
              speed_hz=None, t0_s: float = 0.0) -> Waterfall:
    """Short-time amplitude spectra of a signal whose speed varies (run-up/run-down).

    Parameters
    ----------
    x : array [unit]
    fs_hz : float [Hz]
    segment_s : float [s]
        Slice length (frequency resolution 1/segment_s).
    overlap : float [-]
        Slice overlap fraction in [0, 1).
    window : str
        scipy.signal window name.
    speed_hz : array [Hz] or callable t [s] → [Hz], optional
        Reference shaft frequency, sampled like ``x``; the magnitudes of its slice means give the order axis
        (either sense of rotation; a slice at standstill is an error).
    t0_s : float [s]
        Time of the first sample.
    """
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    nseg = int(round(check_real("segment_s", segment_s, 0.0, lo_open=True, unit="s") * fs))
    nseg = check_int("segment_s·fs_hz (samples)", nseg, 8, x.size)
    ov = check_real("overlap", overlap, 0.0, 1.0, hi_open=True)
    hop = max(1, int(round(nseg * (1.0 - ov))))
    w = _window(window, nseg)
    segs = np.lib.stride_tricks.sliding_window_view(x, nseg)[::hop]
    segs = scipy.signal.detrend(segs, axis=1, type="constant")
    amp = _one_sided_amplitude(scipy.fft.rfft(segs * w, axis=1), w)
    starts = np.arange(segs.shape[0]) * hop
    tc = t0_s + (starts + 0.5 * (nseg - 1)) / fs
    shaft = None
    if speed_hz is not None:
        sp = speed_hz(t0_s + np.arange(x.size) / fs) if callable(speed_hz) else np.asarray(speed_hz, float)
        if sp.shape != x.shape:
            raise ParameterError("speed_hz", f"array of shape {sp.shape}", f"must be sampled like x {x.shape}")
        # a shaft frequency is a magnitude: a shaft turning in −z (negative speed channel) has positive orders
        shaft = np.abs([sp[s:s + nseg].mean() for s in starts])
        if not np.all(shaft > 0):
            raise ParameterError("speed_hz", f"slice mean {float(np.min(shaft)):g} Hz",
                                 "must be non-zero in every slice (no order axis at standstill)")
    return Waterfall(tc, scipy.fft.rfftfreq(nseg, 1.0 / fs), amp, shaft, str(window), w)


def order_track(wf: Waterfall, order: float, *, search_bins: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude of one order through a run-up.

    Parameters
    ----------
    wf : Waterfall
        With ``shaft_hz`` set.
    order : float [-]
        Order of the reference shaft (e.g. z₁ for the mesh frequency).
    search_bins : int
        Search ±bins around order·shaft_hz for the line's largest bin [bins].

    Returns
    -------
    shaft_hz : ndarray [Hz]
    amplitude : ndarray [unit]
        Refined line amplitude in each slice.
    """
    if wf.shaft_hz is None:
        raise ParameterError("wf.shaft_hz", None, "order tracking needs the speed signal (waterfall(speed_hz=...))")
    order = check_real("order", order, 0.0, lo_open=True)
    n = 2 * (wf.frequency_hz.size - 1) if wf._w is None else wf._w.size
    fs = wf.df_hz * n
    out = np.empty(wf.time_s.size)
    for i in range(wf.time_s.size):
        spec = Spectrum(wf.frequency_hz, wf.amplitude[i], np.zeros_like(wf.amplitude[i]), wf.window, fs, n,
                        None, wf._w)
        out[i] = spec.amplitude_at(order * wf.shaft_hz[i], search_bins).amplitude
    return wf.shaft_hz.copy(), out


# ------------------------------------------------------------------------------------------ order domain
def speed_from_tacho(tacho, fs_hz: float, *, pulses_per_rev: int = 1, level: float | None = None) -> np.ndarray:
    """Shaft frequency [Hz] at every sample of a tacho (once-per-rev or encoder) pulse train.

    Pulse times are the rising crossings of ``level`` (default: halfway between the 1st and 99th percentile),
    interpolated linearly between samples; the speed between two pulses is 1/(ppr·Δt), placed at their mid
    time and interpolated linearly to the samples (held constant beyond the first/last pulse pair).

    Parameters
    ----------
    tacho : array [any unit]
    fs_hz : float [Hz]
    pulses_per_rev : int
        Pulses per revolution [-].
    level : float [unit of tacho], optional
    """
    x = _as_signal(tacho, "tacho")
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    ppr = check_int("pulses_per_rev", pulses_per_rev, 1)
    lv = 0.5 * (np.percentile(x, 1) + np.percentile(x, 99)) if level is None else float(level)
    i = np.flatnonzero((x[:-1] < lv) & (x[1:] >= lv))
    if i.size < 3:
        raise ParameterError("tacho", f"{i.size} pulses", "must hold at least 3 pulses crossing the level "
                                                         f"{lv:g} (check pulses_per_rev and level)")
    tp = (i + (lv - x[i]) / (x[i + 1] - x[i])) / fs
    mid = 0.5 * (tp[1:] + tp[:-1])
    f = 1.0 / (ppr * np.diff(tp))
    return np.interp(np.arange(x.size) / fs, mid, f)


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """Speed of a shaft through a record, estimated from one of its order lines (:func:`estimate_speed_profile`).

    Attributes
    ----------
    speed_hz : ndarray [Hz]
        Shaft rotation frequency at every sample (input of :func:`angular_resample`).
    angle_rev : ndarray [rev]
        Shaft angle at every sample, 0 at the first one.
    order : float [-]
        The order line tracked (e.g. the teeth for 1×GMF).
    ridge_time_s, ridge_speed_hz : ndarray [s], [Hz]
        First stage: slice centres and the speed read off the line's ridge in the short-time spectra.
    line_snr_db : float [dB]
        Median over the slices of the ridge amplitude over the local noise of its slice.
    correction_rev : float [rev]
        Largest angle change of the last refinement (convergence: ≪ 1/order).
    notes : tuple of str
    """

    speed_hz: np.ndarray
    angle_rev: np.ndarray
    order: float
    ridge_time_s: np.ndarray
    ridge_speed_hz: np.ndarray
    line_snr_db: float
    correction_rev: float
    notes: tuple = ()


def _harmonic_score(amp: np.ndarray, lo: int, hi: int, harmonics: int) -> np.ndarray:
    """Score of the bins lo…hi of every slice (rows of ``amp``) as the tracked line: Σ_h log(max(A(h·k), floor))/h
    over its harmonics h = 1…``harmonics`` (A(h·k) the largest bin within ±h/2 of h·k, floor the slice's median
    bin), so that neither the line's own harmonic (at twice the speed) nor its sub-harmonic scores as high."""
    n_bins = amp.shape[1]
    floor = np.maximum(np.median(amp[:, 1:], axis=1, keepdims=True), 1e-300)
    ks = np.arange(lo, hi + 1)
    score = np.zeros((amp.shape[0], ks.size))
    for h in range(1, harmonics + 1):
        off = np.arange(-(h // 2), h // 2 + 1)
        idx = h * ks[:, None] + off[None, :]
        inside = np.all(idx < n_bins, axis=1)
        a = np.max(amp[:, np.minimum(idx, n_bins - 1)], axis=2)
        a = np.where(inside[None, :], a, floor)
        score += np.log(np.maximum(a, floor)) / h
    return score


def _ridge(score: np.ndarray, lo: int, max_jump: int) -> np.ndarray:
    """Bin per slice (rows of ``score``, whose columns are the bins lo, lo + 1, …) of the path that maximises the
    summed score with at most ``max_jump`` bins between neighbouring slices (dynamic programming)."""
    la = score
    n_s, n_b = la.shape
    score = la[0].copy()
    back = np.zeros((n_s, n_b), dtype=int)
    for i in range(1, n_s):
        # best predecessor within ±max_jump: a sliding maximum
        pad = np.concatenate([np.full(max_jump, -np.inf), score, np.full(max_jump, -np.inf)])
        win = np.lib.stride_tricks.sliding_window_view(pad, 2 * max_jump + 1)
        j = np.argmax(win, axis=1)
        back[i] = np.arange(n_b) + j - max_jump
        score = win[np.arange(n_b), j] + la[i]
    path = np.empty(n_s, dtype=int)
    path[-1] = int(np.argmax(score))
    for i in range(n_s - 1, 0, -1):
        path[i - 1] = back[i, path[i]]
    return path + lo


# Kernel width of the ridge's local quadratic regression in units of 1/(2πσ) (σ the demodulation's low-pass):
# what the ridge keeps above σ the demodulation cannot correct; the regression passes 41 % of a ripple at 2σ with
# a kernel of 1/(2πσ), 6 % with 1.5/(2πσ) (its transfer: 0.91/0.69 at σ, 0.06/0.0004 at 3σ). Measured
# (validation/field_data.md): a linear run-up's speed error at its ends 0.012 % → 0.0017 %; the cost, a larger
# bias of fast-curving profiles next to the ends, is taken out by the end windows' direct fit (step 3).
RIDGE_KERNEL_FACTOR = 1.5


def _lowpass(z: np.ndarray, fs: float, sigma_hz: float) -> np.ndarray:
    """Gaussian low-pass (transfer exp(−f²/2σ²)) of a slowly turning phasor ``z`` (complex), its ends continued
    over 5 kernel widths by point reflection of the phase (ψ(−t) = 2ψ(0) − ψ(t), the magnitude mirrored), so
    that a linear phase trend — a speed error — runs on through the ends and is corrected there too; ψ(0) is
    read from a first pass with plain mirroring."""
    m = min(z.size - 1, int(np.ceil(5.0 * fs / (2 * np.pi * sigma_hz))))
    n = scipy.fft.next_fast_len(z.size + 2 * m)
    h = np.exp(-0.5 * (scipy.fft.fftfreq(n, 1.0 / fs) / sigma_hz) ** 2)

    def filtered(left, right):
        return scipy.fft.ifft(scipy.fft.fft(np.concatenate([left, z, right]), n) * h)[m:m + z.size]
    first = filtered(z[m:0:-1], z[-2:-m - 2:-1])
    u0, u1 = (first[i] / abs(first[i]) if abs(first[i]) > 0 else 1.0 for i in (0, -1))
    return filtered(np.conj(z[m:0:-1]) * u0 ** 2, np.conj(z[-2:-m - 2:-1]) * u1 ** 2)


def _demodulate(x, fs: float, theta: np.ndarray, order: float, n_h: int, sigma_hz: float, steps: int,
                alone_first: bool = True) -> tuple[np.ndarray, float]:
    """The shaft angle ``theta`` [rev] corrected by ``steps`` phase-demodulation steps of the line of ``order`` in
    ``x``: the signal shifted by exp(−2πi·h·order·θ), low-passed (:func:`_lowpass`, σ ``sigma_hz``), leaves the
    angle error × 2π·h·order. The harmonics h ≤ ``n_h`` each give the angle error from their own phase, weighted
    by (h |z_h|)² sample by sample (the inverse variance in white noise: a stronger 2×GMF sharpens the estimate, a
    harmonic a resonance swallows drops out) — from the second step on if ``alone_first``. Returns the angle and
    the last step's largest correction [rev]."""
    corr = math.inf
    for it in range(steps):
        parts, weights = [], []
        for h in range(1, (n_h if it or not alone_first else 1) + 1):
            z = _lowpass(x * np.exp(-2j * np.pi * h * order * theta), fs, sigma_hz)
            dpsi = np.unwrap(np.angle(z))
            parts.append((dpsi - dpsi[0]) / (2 * np.pi * h * order))
            weights.append((h * np.abs(z)) ** 2)
        w_sum = np.sum(weights, axis=0)
        # the harmonics' arbitrary phase offsets aligned on the first one's (weighted mean difference) before they
        # are combined with weights that vary through the record
        step = sum(w * (st + np.sum(w * weights[0] * (parts[0] - st)) / np.sum(w * weights[0]))
                   for w, st in zip(weights, parts)) / np.maximum(w_sum, 1e-300)
        step -= step[0]
        theta = theta + step
        corr = float(np.max(np.abs(step - step.mean())))
    return theta, corr


END_WINDOW_KERNELS = 4.0     # end windows of the speed profile's last stage [1/(2πσ)]
END_PHASE_DEGREE = 7         # polynomial degree of the angle correction in an end window [-]
END_SIGNIFICANCE = 3.0       # an end window's speed correction is applied beyond this many standard deviations [-]


def _orders_present(x, fs: float, theta: np.ndarray, wanted: Sequence[float], resolution: float,
                    max_lines: int = 30) -> np.ndarray:
    """The orders ``wanted`` and every other line of the order spectrum of ``x`` resampled on the angle ``theta``
    [rev] that stands above its local noise (:func:`significant_peaks`, at most ``max_lines``), merged where two
    are closer than ``resolution`` [orders] (the stronger kept; ``wanted`` always)."""
    speed = np.maximum(np.gradient(theta, 1.0 / fs, edge_order=2), 1e-9)
    _, xa, spr = angular_resample(x, fs, speed)
    spec = order_spectrum(xa, spr)
    found = significant_peaks(spec, n_peaks=max_lines, fmin_hz=resolution, fmax_hz=0.45 * spr)
    out = list(wanted)
    for pk in sorted(found, key=lambda q: -q.amplitude):
        if all(abs(pk.frequency_hz - v) >= resolution for v in out):
            out.append(pk.frequency_hz)
    return np.array(out)


def _end_windows(n: int, n_window: int):
    """The two end windows of a record of ``n`` samples: (side, sample indices from the record's end inwards)
    for side 0 (start) and 1 (end), and u (0 at the record's end, 1 at the window's inner end) with the taper that
    is 1 over the window's outer half and falls to 0 over its inner half (cosine)."""
    u = np.arange(n_window) / (n_window - 1)
    taper = np.where(u <= 0.5, 1.0, 0.5 * (1.0 + np.cos(2 * np.pi * (u - 0.5))))
    windows = [(0, np.arange(n_window)), (1, np.arange(n - 1, n - 1 - n_window, -1))]
    return windows, u, taper


def _other_lines_removed(x, fs: float, theta: np.ndarray, orders: np.ndarray, n_keep: int, n_window: int,
                         max_rows: int = 40000) -> np.ndarray:
    """``x`` with the lines ``orders[n_keep:]`` taken out within ``n_window`` samples of each end of the record:
    there every line of ``orders`` [-] is fitted with constant amplitudes on the angle ``theta`` [rev] (least
    squares, at most ``max_rows`` samples, every k-th) and the fitted others subtracted, in full over the window's
    outer half and blended out (cosine taper) over its inner half. Near the ends the demodulation's low-pass sees
    one side only and a line one order away leaks into the tracked line's phase; in the interior it is
    suppressed by the low-pass and stays."""
    out = np.array(x, dtype=float)
    windows, _, blend = _end_windows(x.size, n_window)
    rows = np.arange(0, n_window, max(1, int(np.ceil(n_window / max_rows))))
    for _, idx in windows:
        ph = 2 * np.pi * orders[None, :] * theta[idx][:, None]
        A = np.concatenate([np.cos(ph), np.sin(ph)], axis=1)
        ab = np.linalg.lstsq(A[rows], x[idx[rows]], rcond=None)[0]
        others = np.r_[np.arange(n_keep, orders.size), orders.size + np.arange(n_keep, orders.size)]
        out[idx] -= blend * (A[:, others] @ ab[others])
    return out


END_ENVELOPE_DEGREE = 4      # magnitude envelope of the tracked harmonics in an end window [-]


def _envelope_columns(u, lines):
    """Columns u^j · line_k(u), j = 1 … ``END_ENVELOPE_DEGREE``, for each row of ``lines`` (k, rows): the
    derivative of the model by the magnitude envelopes g_k(u) = 1 + Σ_j e_kj u^j."""
    if lines.shape[0] == 0:
        return np.zeros((u.size, 0))
    P = u[:, None] ** np.arange(1, END_ENVELOPE_DEGREE + 1)[None, :]
    return (lines.T[:, :, None] * P[:, None, :]).reshape(u.size, -1)


def _lines_fit(y, th, orders, g, u, n_env):
    """The lines ``orders`` on the angle ``th`` [rev] with magnitude envelopes ``g`` (rows, lines) fitted to
    ``y`` by least squares: the columns A = [g cos, g sin], the amplitudes, the model's derivative by an angle
    change ∂x/∂δ and by the first ``n_env`` lines' envelope coefficients (:func:`_envelope_columns`)."""
    ph = 2 * np.pi * orders[None, :] * th[:, None]
    C, S = np.cos(ph), np.sin(ph)
    A = np.concatenate([g * C, g * S], axis=1)
    ab = np.linalg.lstsq(A, y, rcond=None)[0]
    a, b = ab[:orders.size], ab[orders.size:]
    dy = (2 * np.pi * orders[None, :] * g * (b[None, :] * C - a[None, :] * S)).sum(axis=1)
    E = _envelope_columns(u, a[:n_env, None] * C[:, :n_env].T + b[:n_env, None] * S[:, :n_env].T)
    return A, ab, dy, E


def _end_degree(y, fit, u, degree):
    """The degree (1 … ``degree``) of an end window's angle correction polynomial by the Bayesian information
    criterion, m ln(RSS/m) + k ln m, on the fit ``fit`` (:func:`_lines_fit`) linearised about no correction (one
    QR factorisation gives every nested model's residual). The slope at the window's end scatters ≈ 8× more at degree 7 than at 3
    (validation/field_data.md): a noisy record keeps a low degree, a clean one takes what its correction needs."""
    A, _, dy, E = fit
    J = np.concatenate([A, E, dy[:, None] * u[:, None] ** np.arange(1, degree + 1)[None, :]], axis=1)
    q, _ = np.linalg.qr(J)
    proj = (q.T @ y) ** 2
    n_lin = A.shape[1] + E.shape[1]
    rss = y @ y - np.cumsum(proj)[n_lin - 1 + np.arange(1, degree + 1)]
    m = y.size
    k = n_lin + np.arange(1, degree + 1)
    crit = m * np.log(np.maximum(rss, 1e-300) / m) + np.log(m) * k
    return int(np.argmin(crit)) + 1


def _ends_demodulated(x, fs: float, theta: np.ndarray, speed: np.ndarray, order: float, n_h: int, sigma_hz: float,
                      steps: int, n_window: int) -> np.ndarray:
    """The speed [Hz] within ``n_window`` samples of each end replaced by that of ``steps`` demodulation steps
    (:func:`_demodulate`) of ``x`` on a stretch of the record at that end, ``n_window`` + 6 kernels 1/(2πσ) long,
    blended back over the 2 kernels past the window (cosine taper); the stretch's own cut lies 4 kernels further
    in. The cost does not grow with the record."""
    speed = speed.copy()
    kern = fs / (2 * np.pi * sigma_hz)
    n_seg = min(x.size, n_window + int(6 * kern))
    i = np.arange(n_seg)
    ramp = np.clip((i - n_window) / (2 * kern), 0.0, 1.0)
    w = 0.5 * (1.0 + np.cos(np.pi * ramp))
    for seg, wt in ((slice(0, n_seg), w), (slice(x.size - n_seg, x.size), w[::-1])):
        th, _ = _demodulate(x[seg], fs, theta[seg], order, n_h, sigma_hz, steps, alone_first=False)
        speed[seg] += wt * (np.gradient(th, 1.0 / fs, edge_order=2) - speed[seg])
    return speed


def _refine_ends(x, fs: float, theta: np.ndarray, speed: np.ndarray, orders: np.ndarray, n_window: int,
                 n_env: int = 0, degree: int = END_PHASE_DEGREE, steps: int = 6,
                 max_rows: int = 40000) -> tuple[np.ndarray, float]:
    """The speed [Hz] within ``n_window`` samples of each end of the record corrected by a direct fit of the
    signal there: x ≈ Σ_k g_k(u) [a_k cos 2π o_k (θ + δ) + b_k sin 2π o_k (θ + δ)] over the ``orders`` o_k
    (the first ``n_env`` — the tracked harmonics — with magnitude envelopes g_k = 1 + Σ_{j≤4} e_kj u^j, which
    follow a resonance crossed in the window without absorbing the angle; the others constant) with the angle
    correction δ(u) = Σ_{j=1..d} p_j u^j [rev] (u = 0 at the
    record's end, 1 at the window's inner end; d ≤ ``degree`` by :func:`_end_degree`), by Gauss–Newton (the amplitudes eliminated at every step). The
    speed gains dδ/dt = c shrunk by max(0, 1 − k² var / c²) (var from the fit's covariance, k =
    ``END_SIGNIFICANCE``), blended out over the window's inner half (cosine taper), where the demodulation holds.
    At most ``max_rows`` samples enter the fit (every k-th, the highest order kept below their Nyquist).
    Returns the speed and the largest correction relative to the speed [-]."""
    speed = speed.copy()
    largest = 0.0
    windows, u, blend = _end_windows(x.size, n_window)
    f_top = float(np.max(orders)) * float(np.max(np.abs(speed)))              # highest line [Hz]
    stride = max(1, min(int(np.ceil(n_window / max_rows)), int(fs / (2.5 * max(f_top, 1e-9)))))
    rows = np.arange(0, n_window, stride)
    n_lin = 2 * orders.size
    for side, idx in windows:
        y, th = x[idx[rows]], theta[idx[rows]]
        fit = _lines_fit(y, th, orders, np.ones((y.size, orders.size)), u[rows], n_env)      # no correction yet
        d = _end_degree(y, fit, u[rows], degree)
        U = u[rows, None] ** np.arange(1, d + 1)[None, :]
        P = u[rows, None] ** np.arange(1, END_ENVELOPE_DEGREE + 1)[None, :]
        p = np.zeros(d)
        e = np.zeros((n_env, END_ENVELOPE_DEGREE))
        for it in range(steps):
            if it:
                g = np.ones((y.size, orders.size))
                g[:, :n_env] += P @ e.T
                fit = _lines_fit(y, th + U @ p, orders, g, u[rows], n_env)
            A, ab, dy, E = fit
            J = np.concatenate([A, E, dy[:, None] * U], axis=1)
            step = np.linalg.lstsq(J, y - A @ ab, rcond=None)[0]
            n_fix = n_lin + E.shape[1]
            e = e + step[n_lin:n_fix].reshape(n_env, END_ENVELOPE_DEGREE)
            p = p + step[n_fix:]
        resid = (y - A @ ab) - J @ step
        cov = np.linalg.pinv(J.T @ J)[n_fix:, n_fix:] * (resid @ resid) / max(y.size - J.shape[1], 1)
        # dδ/dt [Hz] at every sample of the window and its variance
        dU = np.arange(1, d + 1)[None, :] * u[:, None] ** np.arange(d)[None, :] \
            * (fs / (n_window - 1)) * (1.0 if side == 0 else -1.0)
        corr = dU @ p
        var = np.einsum("ij,jk,ik->i", dU, cov, dU)
        # applied where it stands out of its own scatter: none within END_SIGNIFICANCE standard deviations of
        # zero, shrunk by 1 − (k σ / c)² beyond (positive-part shrinkage; a near-constant speed in a noisy record
        # keeps the demodulation's ends)
        keep = np.maximum(0.0, 1.0 - END_SIGNIFICANCE ** 2 * var / np.maximum(corr ** 2, 1e-300))
        speed[idx] += blend * corr * keep
        largest = max(largest, float(np.max(np.abs(corr) / np.abs(speed[idx]))))
    return speed, largest


def estimate_speed_profile(x, fs_hz: float, order: float, speed_range_hz: tuple[float, float], *,
                           segment_s: float | None = None, separation_orders: float = 0.5, iterations: int = 3,
                           harmonics: int = 3, t0_s: float = 0.0) -> SpeedProfile:
    """The speed profile of a run-up/run-down without a tacho, from one order line of the signal itself.

    1. short-time spectra (Hann, 7/8 overlap): the line of order ``order`` is followed through the slices as
       the ridge within order × ``speed_range_hz`` of the largest summed score — log amplitude of the line and,
       weighted 1/h, of its harmonics h ≤ ``harmonics`` (no lock on 2×GMF at twice the speed) — with a bounded
       step between slices, refined between bins (Gaussian interpolation; the power centroid where the line
       sweeps over ≥ 6 bins within a slice), smoothed by a local quadratic regression (the local quadratics of
       neighbouring slices blended between their centres) → a first speed profile;
    2. phase demodulation (as Bonnardot, Badaoui, Randall, Danière & Guillet, MSSP 19 (2005) 766–785): the
       signal is shifted by exp(−2πi·order·θ(t)) with the current angle θ, low-passed (Gaussian, σ = 1/5 of
       the distance ``separation_orders`` × the lowest speed to the nearest other line), and the phase left is
       the angle error × 2π·order; θ is corrected and the step repeated ``iterations`` times — from the second
       step on with the line's harmonics h ≤ ``harmonics`` as well, each angle error weighted by (h |z_h|)²
       sample by sample (a harmonic that a resonance swallows drops out; a stronger 2×GMF sharpens the
       estimate). The speed is dθ/dt;
    3. the record's ends, where the low-pass of step 2 sees one side only: within 4/(2πσ) of each end the lines
       other than the tracked harmonics are taken out (a line one order away leaks into the demodulation
       there) and the demodulation is repeated on a stretch at each end; then the signal there is fitted
       directly — every line of the order spectrum standing above its noise, the tracked harmonics with
       magnitude envelopes, the others constant, and an angle correction polynomial in time (degree ≤ 7 by the
       Bayesian information criterion) by Gauss–Newton — and the speed takes the correction's derivative where
       it stands out of its own scatter (beyond 3 standard deviations, shrunk by 1 − (3σ/c)²), blended out
       towards the window's inner end (validation/field_data.md); skipped when the record is shorter than
       three windows, and with a notice when the fit does not settle.

    Parameters
    ----------
    x : array [unit]
    fs_hz : float [Hz]
    order : float [-]
        Order of the line tracked (of the shaft whose speed is wanted), e.g. the teeth for 1×GMF.
    speed_range_hz : (float, float) [Hz]
        The shaft's lowest and highest speed during the record (bounds of the ridge search).
    segment_s : float [s], optional
        Slice length of step 1; default √(T / (order·Δspeed)) (the line moves ≈ one bin per slice in a steady
        ramp over the record T), at least 3 revolutions at the lowest speed, at most T/4.
    separation_orders : float [-]
        Distance of the nearest other line from the tracked order (1 for shaft sidebands; the mate's shaft
        order if lower).
    iterations : int
        Phase-demodulation steps.
    harmonics : int
        Harmonics of the tracked line in the ridge score and the phase demodulation (1: the line alone).
    t0_s : float [s]
        Time of the first sample (for ``ridge_time_s``).
    """
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    o = check_real("order", order, 0.0, lo_open=True)
    try:
        lo, hi = (float(v) for v in speed_range_hz)
    except (TypeError, ValueError):
        raise ParameterError("speed_range_hz", speed_range_hz, "must be two speeds (lowest, highest) [Hz]") from None
    lo = check_real("speed_range_hz[0]", lo, 0.0, lo_open=True, unit="Hz")
    hi = check_real("speed_range_hz[1]", hi, lo, 0.5 * fs / o, hi_open=True, unit="Hz (the line below Nyquist)")
    sep = check_real("separation_orders", separation_orders, 0.0, lo_open=True)
    n_it = check_int("iterations", iterations, 1, 50)
    T = x.size / fs
    if segment_s is None:
        seg = math.sqrt(T / (o * max(hi - lo, 1e-3 * hi)))
        seg = min(max(seg, 3.0 / lo), T / 4)
    else:
        seg = check_real("segment_s", segment_s, 8 / fs, T / 2, unit="s")
    wf = waterfall(x, fs, segment_s=seg, overlap=0.875)
    df = wf.df_hz
    k_lo = max(1, int(np.floor(o * lo / df)) - 1)
    k_hi = min(wf.frequency_hz.size - 2, int(np.ceil(o * hi / df)) + 1)
    if k_hi - k_lo < 2:
        k_lo, k_hi = max(1, k_lo - 1), min(wf.frequency_hz.size - 2, k_hi + 1)
    hop_s = wf.time_s[1] - wf.time_s[0] if wf.time_s.size > 1 else T
    # the steepest sweep allowed: the whole range in a tenth of the record, 3 bins at least
    jump = max(3, int(np.ceil(o * (hi - lo) / df * hop_s / (0.1 * T))))
    path = _ridge(_harmonic_score(wf.amplitude, k_lo, k_hi, check_int("harmonics", harmonics, 1, 10)), k_lo, jump)
    rows = np.arange(path.size)
    # onto the line's own largest bin (the harmonics' score may favour a neighbour by one bin)
    near = wf.amplitude[rows[:, None], np.clip(path[:, None] + np.array([-1, 0, 1]), 1, wf.frequency_hz.size - 2)]
    path = np.clip(path + np.argmax(near, axis=1) - 1, 1, wf.frequency_hz.size - 2)
    la = np.log(np.maximum(wf.amplitude[rows[:, None], path[:, None] + np.array([-1, 0, 1])], 1e-300))
    den = la[:, 0] - 2 * la[:, 1] + la[:, 2]
    d = np.where(den < 0, 0.5 * (la[:, 0] - la[:, 2]) / np.where(den < 0, den, -1.0), 0.0)
    ridge_hz = (path + np.clip(d, -0.5, 0.5)) * df / o
    # where the line sweeps over ≥ 6 bins within a slice its spectrum is a rippled plateau: the power centroid of
    # the plateau (± half the sweep + 3 bins) is the window-weighted mean of the instantaneous frequency, exact
    # for a linear sweep alone (time–frequency moment identity; sidebands either side, swept alike, nearly cancel)
    if path.size > 2:
        sweep = np.abs(np.gradient(ridge_hz, hop_s)) * o * seg / df          # [bins per slice]
        n_bins = wf.frequency_hz.size
        for i in np.flatnonzero(sweep >= 6.0):
            half = int(np.ceil(0.5 * sweep[i])) + 3
            kk = np.arange(max(1, path[i] - half), min(n_bins - 1, path[i] + half + 1))
            pw = wf.amplitude[i, kk] ** 2
            ridge_hz[i] = float(np.sum(kk * pw) / np.sum(pw)) * df / o
    noise = np.array([noise_floor(Spectrum(wf.frequency_hz, a, a, "hann", fs, wf._w.size, None, wf._w), kk * df, 60)
                      for a, kk in zip(wf.amplitude, path)])
    snr = float(np.median(20 * np.log10(wf.amplitude[rows, path] / noise)))
    notes = []
    if T * lo < 8:
        notes.append(f"the record holds {T * lo:.3g} revolutions at the lowest speed ({lo:g} Hz): too short to "
                     "follow the speed (≥ 8 needed); the profile is unreliable")
    if snr < FLOOR_MARGIN_DB:
        notes.append(f"the order-{o:g} line stands only {snr:.3g} dB above the noise of the short-time spectra "
                     f"(median over the slices): the speed profile is unreliable; track a stronger order")
    t = np.arange(x.size) / fs
    tc = wf.time_s
    sigma = 0.2 * sep * lo                  # [Hz] low-pass of the demodulation
    # the ridge smoothed to the band the demodulation corrects (local quadratic regression with a Gaussian kernel
    # of RIDGE_KERNEL_FACTOR/(2πσ): no bias at the ends for a steady ramp or a constant acceleration of the speed),
    # interpolated; beyond the first/last slice centre the local quadratic of the end slice runs on
    if tc.size > 3:
        tau = RIDGE_KERNEL_FACTOR / (2 * np.pi * sigma)
        coef = np.empty((tc.size, 3))
        for j in range(tc.size):
            u = tc - tc[j]
            sw = np.sqrt(np.exp(-0.5 * (u / tau) ** 2))
            coef[j] = np.linalg.lstsq(sw[:, None] * np.stack([np.ones_like(u), u, u ** 2], axis=1), sw * ridge_hz,
                                      rcond=None)[0]
        # between two slice centres the two local quadratics blended linearly (a linear interpolation of their
        # values alone leaves a ripple f''·hop²/8 at the slice rate, far above σ, which no demodulation step sees)
        j = np.clip(np.searchsorted(tc, t, side="right") - 1, 0, tc.size - 2)
        w = np.clip((t - tc[j]) / (tc[j + 1] - tc[j]), 0.0, 1.0)
        u0, u1 = t - tc[j], t - tc[j + 1]
        f_hat = (1 - w) * (coef[j, 0] + coef[j, 1] * u0 + coef[j, 2] * u0 ** 2) \
            + w * (coef[j + 1, 0] + coef[j + 1, 1] * u1 + coef[j + 1, 2] * u1 ** 2)
        for m, j in ((t < tc[0], 0), (t > tc[-1], -1)):
            u = t[m] - tc[j]
            f_hat[m] = coef[j, 0] + coef[j, 1] * u + coef[j, 2] * u ** 2
    else:
        f_hat = np.interp(t, tc, ridge_hz)
    if np.min(f_hat) <= 0:
        f_hat = np.maximum(f_hat, 0.5 * lo)
    theta = shaft_angle(f_hat, fs)
    # harmonics h·order of the line below Nyquist join the demodulation from the second step on
    n_h = max(1, min(int(harmonics), int(0.5 * fs / (o * hi * (1 + 1e-3)))))
    theta, corr = _demodulate(x, fs, theta, o, n_h, sigma, n_it)
    speed = np.gradient(theta, 1.0 / fs, edge_order=2)
    # 3. the record's ends, where the demodulation's low-pass sees one side only: a direct fit of the signal
    # there with a polynomial angle correction and every line that stands above the noise in the model
    n_end = int(END_WINDOW_KERNELS * fs / (2 * np.pi * sigma))
    if n_end >= 64 and 3 * n_end <= x.size:
        lines = _orders_present(x, fs, theta, [h * o for h in range(1, n_h + 1)],
                                resolution=1.5 * fs / (n_end * lo))
        if lines.size > n_h:
            # the other lines taken out near the ends, where they leak into the demodulation, and the
            # demodulation repeated there (validation/field_data.md: a sideband one order away, 0.02 % at the start)
            speed = _ends_demodulated(_other_lines_removed(x, fs, theta, lines, n_h, n_end), fs, theta, speed,
                                      o, n_h, sigma, n_it, n_end)
            theta = shaft_angle(speed, fs)
        refined, largest = _refine_ends(x, fs, theta, speed, lines, n_end, n_env=n_h)
        if np.all(np.isfinite(refined)) and largest < 0.05:
            speed = refined
            theta = shaft_angle(speed, fs)
        else:
            notes.append(f"the fit of the record's ends did not settle (correction {100 * largest:.3g} % of the "
                         "speed): their first and last ≈ 1/(2πσ) rest on the demodulation alone")
    outside = float(np.mean((speed < lo * (1 - 1e-3)) | (speed > hi * (1 + 1e-3))))
    if outside > 0.01:
        notes.append(f"the estimated speed leaves the range {lo:g} … {hi:g} Hz in {100 * outside:.3g} % of the record: "
                     "check speed_range_hz and the order tracked")
    if np.min(speed) <= 0:
        notes.append("the estimated speed is not positive everywhere: check speed_range_hz and the order tracked")
        speed = np.maximum(speed, 1e-6 * hi)
    return SpeedProfile(speed, theta - theta[0], o, t0_s + tc, ridge_hz, snr, corr, tuple(notes))


def shaft_angle(speed_hz, fs_hz: float) -> np.ndarray:
    """Shaft angle [rev] at every sample of a speed ``speed_hz`` [Hz] sampled at ``fs_hz`` [Hz]: ∫ f dt by the
    trapezoidal rule, 0 at the first sample (the angle :func:`angular_resample` resamples on)."""
    f = np.asarray(speed_hz, dtype=float)
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) / fs_hz)])


def angular_resample(x, fs_hz: float, speed_hz, *, samples_per_rev: int | None = None,
                     t0_s: float = 0.0) -> tuple[np.ndarray, np.ndarray, int]:
    """Resample ``x`` at equal angles of a shaft whose speed is ``speed_hz`` (computed order tracking).

    The shaft angle θ(t) = ∫ f dt [rev] (trapezoidal rule on the samples); ``x`` is interpolated (cubic
    spline) at the times of θ = n/samples_per_rev. A line of constant order o in a run-up becomes a line at
    o cycles per revolution.

    Parameters
    ----------
    x : array [unit]
    fs_hz : float [Hz]
    speed_hz : float, array sampled like x, or callable t [s] → [Hz]
        Shaft rotation frequency (magnitude: either sense of rotation).
    samples_per_rev : int, optional
        Angular sampling [1/rev]; default: the power of two nearest fs / mean speed (as dense as in time).
    t0_s : float [s]
        Time of the first sample (for a callable speed).

    Returns
    -------
    angle_rev : ndarray [rev]
    x_angle : ndarray [unit]
    samples_per_rev : int
    """
    import scipy.interpolate
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    t = np.arange(x.size) / fs
    if callable(speed_hz):
        sp = np.asarray(speed_hz(t0_s + t), dtype=float)
    else:
        sp = np.broadcast_to(np.asarray(speed_hz, dtype=float), x.shape).astype(float)
    if sp.shape != x.shape:
        raise ParameterError("speed_hz", f"array of shape {sp.shape}", f"must be sampled like x {x.shape}")
    sp = np.abs(sp)
    if not np.all(np.isfinite(sp)) or np.min(sp) <= 0:
        raise ParameterError("speed_hz", f"minimum {float(np.min(sp)):g} Hz", "must be finite and > 0 (no standstill)")
    theta = shaft_angle(sp, fs)
    spr = int(2 ** round(np.log2(fs / np.mean(sp)))) if samples_per_rev is None else \
        check_int("samples_per_rev", samples_per_rev, 4)
    ang = np.arange(int(np.floor(theta[-1] * spr)) + 1) / spr
    t_of = np.interp(ang, theta, t)
    return ang, scipy.interpolate.CubicSpline(t, x)(t_of), spr


def order_spectrum(x_angle, samples_per_rev: int, window: str = "hann", *, whole_revs: bool = True) -> Spectrum:
    """Amplitude spectrum of an angle-domain signal: its ``frequency_hz`` axis is in orders [1/rev]
    (``fs_hz`` = samples per revolution); ``whole_revs`` trims the record to whole revolutions."""
    spr = check_int("samples_per_rev", samples_per_rev, 4)
    x = _as_signal(x_angle, "x_angle")
    if whole_revs and x.size >= spr:
        x = x[: (x.size // spr) * spr]
    return amplitude_spectrum(x, float(spr), window)


def time_synchronous_average(x_angle, samples_per_rev: int) -> tuple[np.ndarray, int]:
    """Average of the whole revolutions of an angle-domain signal → (one revolution [samples_per_rev],
    number of revolutions averaged). What is synchronous with the shaft stays; the rest falls as 1/√n."""
    spr = check_int("samples_per_rev", samples_per_rev, 4)
    x = _as_signal(x_angle, "x_angle")
    n = x.size // spr
    if n < 1:
        raise ParameterError("x_angle", f"{x.size} samples", f"must hold one revolution ({spr} samples)")
    return x[: n * spr].reshape(n, spr).mean(axis=0), n


def _keep_orders(tsa: np.ndarray, remove) -> np.ndarray:
    """``tsa`` (one revolution) with the integer orders in ``remove`` zeroed (exact: every order is on a bin)."""
    X = scipy.fft.rfft(tsa)
    idx = [int(o) for o in remove if 0 <= int(o) < X.size]
    X[idx] = 0.0
    return scipy.fft.irfft(X, n=tsa.size)


@dataclass(frozen=True)
class ConditionIndicators:
    """Gear condition indicators of one shaft's time-synchronous average (:func:`condition_indicators`).

    Attributes
    ----------
    fm0 : float [-]
        Peak-to-peak of the TSA over the sum of the mesh-harmonic amplitudes (Stewart 1977).
    fm4 : float [-]
        Kurtosis of the difference signal: the TSA without shaft orders 1…``n_shaft``, mesh harmonics and
        their first sidebands (Stewart 1977); ≈ 3 for a healthy gear (Gaussian), high for a local fault.
    na4 : float [-]
        Kurtosis of the residual signal (TSA without shaft orders 1…``n_shaft`` and mesh harmonics; sidebands
        kept) normalised by the mean variance of the residuals of the run history (Zakrajsek 1993; with no
        history, by its own variance: then it equals the residual's kurtosis).
    ser : float [-]
        Sideband energy ratio: the sum of the sidebands ±1…±6 shaft orders around 1×GMF over the 1×GMF line
        (Hanna et al., GE Bently Nevada 2011).
    residual, difference : ndarray [unit]
        The two signals (one revolution).
    m6a, m8a : float [-]
        Normalised 6th and 8th moments of the difference signal d (Martin 1989; Zakrajsek, Townsend & Decker,
        NASA TM-105950, 1993): M6A = N² Σ(d − d̄)⁶ / [Σ(d − d̄)²]³, M8A = N³ Σ(d − d̄)⁸ / [Σ(d − d̄)²]⁴; a
        Gaussian d gives 15 and 105, a sine 5/2 and 35/8; more sensitive to a local fault than FM4.
    """

    fm0: float
    fm4: float
    na4: float
    ser: float
    residual: np.ndarray = field(repr=False)
    difference: np.ndarray = field(repr=False)
    m6a: float = math.nan
    m8a: float = math.nan


def _kurtosis(d: np.ndarray, var: float | None = None) -> float:
    return normalised_moment(d, 4, var)


def normalised_moment(d, order: int, var: float | None = None) -> float:
    """Normalised central moment mean((d − d̄)^order) / var^(order/2) [-] of a signal ``d`` [unit]: 4 gives the
    kurtosis (FM4), 6 and 8 Martin's M6A and M8A; ``var`` [unit²] replaces d's own variance (NA4); NaN for a
    constant ``d``."""
    k = check_int("order", order, 2)
    d = np.asarray(d, dtype=float)
    d = d - d.mean()
    v = float(np.mean(d ** 2)) if var is None else float(var)
    return float(np.mean(d ** k) / v ** (k / 2)) if v > 0 else math.nan


def condition_indicators(tsa, teeth: int, *, n_shaft: int = 3, n_sidebands_ser: int = 6,
                         history_residual_var: Sequence[float] = ()) -> ConditionIndicators:
    """FM0, FM4, NA4, M6A, M8A and the sideband energy ratio of a time-synchronous average.

    Definitions as reviewed by Lebold, McClintic, Campbell, Byington & Maynard, "Review of vibration
    analysis methods for gearbox diagnostics and prognostics", Proc. 54th MFPT (2000), and Večeř, Kreidl &
    Šmíd, Acta Polytechnica 45(3) (2005): orders are of the shaft the TSA belongs to, the mesh harmonics at
    k·``teeth``.

    Parameters
    ----------
    tsa : array [unit]
        One revolution (:func:`time_synchronous_average`).
    teeth : int
        Teeth of the gear on that shaft [-].
    n_shaft : int
        Shaft orders 1…n_shaft removed from the residual and difference signals [-].
    n_sidebands_ser : int
        Sidebands each side of 1×GMF in the SER [-].
    history_residual_var : sequence of float [unit²]
        Variances of the residual signals of earlier records of the same gear (NA4's normaliser), this one's
        appended.
    """
    x = _as_signal(tsa, "tsa")
    z = check_int("teeth", teeth, 1)
    n = x.size
    amp = np.abs(scipy.fft.rfft(x)) * 2.0 / n
    kmax = (amp.size - 1) // z
    if kmax < 1:
        raise ParameterError("tsa", f"{n} samples per revolution", f"must resolve order {z} (≥ {2 * z + 2})")
    mesh = [k * z for k in range(1, kmax + 1)]
    shaft = list(range(1, n_shaft + 1))
    fm0 = float(np.ptp(x) / np.sum(amp[mesh]))
    residual = _keep_orders(x - x.mean(), [*shaft, *mesh])
    difference = _keep_orders(residual, [o + s for o in mesh for s in (-1, 1)])
    var = float(np.mean((residual - residual.mean()) ** 2))
    hist = [*map(float, history_residual_var), var]
    na4 = _kurtosis(residual, float(np.mean(hist)))
    sb = [z + s for s in range(-n_sidebands_ser, n_sidebands_ser + 1) if s != 0 and 0 < z + s < amp.size]
    ser = float(np.sum(amp[sb]) / amp[z]) if amp[z] > 0 else math.nan
    return ConditionIndicators(fm0, _kurtosis(difference), na4, ser, residual, difference,
                               normalised_moment(difference, 6), normalised_moment(difference, 8))


def envelope_signal(x, fs_hz: float, centre_hz: float, bandwidth_hz: float) -> np.ndarray:
    """Envelope [unit] of the band ``centre_hz`` ± ``bandwidth_hz``/2 [Hz] of ``x``: ideal band-pass in the
    frequency domain, the magnitude of the analytic signal (Hilbert). A(1 + μ cos 2πf t) cos 2πf_c t with its
    sidebands in the band gives A(1 + μ cos 2πf t)."""
    x = _as_signal(x)
    fs = check_real("fs_hz", fs_hz, 0.0, lo_open=True, unit="Hz")
    fc = check_real("centre_hz", centre_hz, 0.0, fs / 2, lo_open=True, hi_open=True, unit="Hz")
    bw = check_real("bandwidth_hz", bandwidth_hz, 0.0, 2 * min(fc, fs / 2 - fc), lo_open=True, unit="Hz")
    X = scipy.fft.fft(x - x.mean())
    f = scipy.fft.fftfreq(x.size, 1.0 / fs)
    X[(f < fc - bw / 2) | (f > fc + bw / 2)] = 0.0        # keep positive frequencies of the band: analytic
    return np.abs(2.0 * scipy.fft.ifft(X))


def envelope_spectrum(x, fs_hz: float, centre_hz: float, bandwidth_hz: float, window: str = "hann") -> Spectrum:
    """Amplitude spectrum of the envelope of the band ``centre_hz`` ± ``bandwidth_hz``/2 [Hz] (e.g. around a
    GMF harmonic): :func:`envelope_signal`, its mean removed. An amplitude modulation A(1 + μ cos 2πf t) of a
    carrier in the band reads A·μ at f."""
    return amplitude_spectrum(envelope_signal(x, fs_hz, centre_hz, bandwidth_hz), fs_hz, window)


# ------------------------------------------------------------------------------------------------- figure
def annotate_lines(ax, items, xmax: float, *, max_labels: int = 60, slot_fraction: float = 0.012) -> int:
    """Label lines on an axis without overlap: ``items`` are (x, y, text, strength); the strongest first, a
    label is skipped when one already placed is closer than ``slot_fraction`` of the axis width (vertical text
    of fontsize 7 needs ≈ 1.2 % of a 10-inch axis). → number placed."""
    slot = slot_fraction * xmax
    placed: list[float] = []
    for x, y, text, _ in sorted(items, key=lambda it: -it[3]):
        if not text or x > xmax or any(abs(x - q) < slot for q in placed) or len(placed) >= max_labels:
            continue
        placed.append(x)
        ax.annotate(text, (x, y), textcoords="offset points", xytext=(0, 6), ha="center", va="bottom",
                    rotation=90, fontsize=7)
    return len(placed)


def spectrum_figure(spec: Spectrum, peaks: Sequence[Peak] = (), *, unit: str = "", title: str = "",
                    db: bool = False, fmax_hz: float | None = None, ax=None, label: str | None = None,
                    lines: Sequence[tuple[float, str]] = (), log_amplitude: bool = False,
                    range_db: float = 100.0):
    """Amplitude spectrum with lines marked on the curve and labelled without overlap → matplotlib Figure.

    Parameters
    ----------
    spec : Spectrum
    peaks : sequence of Peak
        Marked (▼) on the curve at their frequency; labelled if they carry a label.
    unit : str
        Unit of the amplitude.
    db : bool
        Amplitude in dB re 1 unit (the lowest ``range_db`` [dB] below the top shown).
    fmax_hz : float [Hz], optional
    ax : matplotlib Axes, optional
    label : str, optional
        Legend entry of the curve.
    lines : sequence of (frequency [Hz], label)
        Expected lines to mark (●) and label as well, e.g. every GMF harmonic up to ``fmax_hz``.
    log_amplitude : bool
        Logarithmic amplitude axis (without ``db``), for lines that span decades.
    """
    import matplotlib.pyplot as plt
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(10, 4.8))
    a = spec.amplitude
    y = 20 * np.log10(np.maximum(a, 1e-300)) if db else a
    ax.plot(spec.frequency_hz, y, lw=0.8, label=label)
    xmax = fmax_hz if fmax_hz is not None else spec.frequency_hz[-1]

    def on_curve(f):
        return float(np.interp(f, spec.frequency_hz, y))
    items = []
    for f, lab in lines:
        if f <= xmax:
            ax.plot([f], [on_curve(f)], "o", ms=3.5, mfc="none", color="C2")
            items.append((f, on_curve(f), lab, float(np.interp(f, spec.frequency_hz, a))))
    for p in peaks:
        if p.frequency_hz <= xmax:
            ax.plot([p.frequency_hz], [on_curve(p.frequency_hz)], "v", ms=4, color="C3")
            items.append((p.frequency_hz, on_curve(p.frequency_hz), p.label, p.amplitude))
    annotate_lines(ax, items, xmax)
    ax.set_xlim(0, xmax)
    if db:
        band = y[spec.frequency_hz <= xmax]
        top = float(np.max(band)) if band.size else 0.0
        ax.set_ylim(top - range_db, top + 0.2 * range_db)
    elif log_amplitude:
        ax.set_yscale("log")
        band = a[(spec.frequency_hz <= xmax) & (a > 0)]
        if band.size:
            ax.set_ylim(band.max() * 10 ** (-range_db / 20), band.max() * 10)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"amplitude [{'dB re 1 ' + unit if db else unit}]" if unit else
                  ("amplitude [dB]" if db else "amplitude"))
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    return fig
