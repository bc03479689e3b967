"""Order-tracked waterfall of a run-up or run-down: order amplitudes of a channel against shaft speed.

Computed order tracking with the order-domain functions of :mod:`gearbox_mbs.post.signal`: the shaft angle
θ(t) = ∫ f dt [rev] is integrated from the ``speed.<shaft>`` channel [rad/s] and the channel is resampled at
equal angles (:func:`~gearbox_mbs.post.signal.angular_resample`); the angle-domain record is cut into slices of
``revs_per_slice`` revolutions (overlapping), and each slice's amplitude spectrum over orders
(:func:`~gearbox_mbs.post.signal.order_spectrum`) is one row of the waterfall. A line of constant order — the
mesh frequency and its harmonics, the shaft orders — stays on one order bin however fast the speed changes, so
its amplitude is read without the smearing of a time-domain STFT (:func:`~gearbox_mbs.post.signal.waterfall`).

Each slice is labelled with the shaft speed averaged over the slice with the spectral window's weights [1/min]
(the speed at which a slowly varying order amplitude is read). Order resolution 1/``revs_per_slice``; speed
resolution the speed change over one slice: choose the slice short enough for the sweep rate, long enough to
separate the orders of interest.

>>> wf = order_waterfall(res, "mesh_force.pinion-gear.L", shaft="input")      # doctest: +SKIP
>>> speed_rpm, amp_n = wf.speed_rpm, wf.order_cut(wf.gmf_order)               # doctest: +SKIP
>>> fig = waterfall_figure(wf)                                                # doctest: +SKIP
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from gearbox_mbs.errors import ParameterError, check_int, check_real
from gearbox_mbs.post import signal as sig
from gearbox_mbs.post.run_info import RunInfo

__all__ = ["OrderWaterfall", "order_waterfall", "order_waterfall_arrays", "gmf_order", "waterfall_figure",
           "order_cuts_figure"]

#: GMF harmonics marked in the figures [-]
GMF_HARMONICS = (1, 2, 3, 4)


@dataclass(frozen=True, eq=False)
class OrderWaterfall:
    """Order spectra of a channel in slices of constant angular length.

    Attributes
    ----------
    speed_rpm : (n_slices,) shaft speed of each slice (window-weighted mean of |speed|) [1/min]
    time_s : (n_slices,) time at the centre angle of each slice [s]
    order : (n_bins,) order axis k / revs_per_slice [-] (cycles per revolution of the reference shaft)
    amplitude : (n_slices, n_bins) peak amplitude per order bin [unit of the channel]
    revs_per_slice : slice length [rev]; samples_per_rev : angular sampling [1/rev]
    channel, shaft, unit : names and the channel's unit
    gmf_order : mesh order of the reference shaft (teeth of its gear on the first mesh) [-], or None
    window : spectral window (scipy.signal name)
    """

    speed_rpm: np.ndarray
    time_s: np.ndarray
    order: np.ndarray
    amplitude: np.ndarray
    revs_per_slice: float
    samples_per_rev: int
    channel: str = ""
    shaft: str = ""
    unit: str = ""
    gmf_order: float | None = None
    window: str = "hann"
    _spectra: list = field(repr=False, default_factory=list)

    @property
    def d_order(self) -> float:
        """Order resolution (bin spacing) [-]."""
        return float(self.order[1] - self.order[0])

    def order_cut(self, order: float, search_bins: int = 2) -> np.ndarray:
        """(n_slices,) amplitude of the line of order ``order`` [-] in each slice [unit]: the largest bin within
        ±``search_bins`` of it, refined between bins (exact for one line, any window)."""
        o = check_real("order", order, 0.0, 0.5 * self.samples_per_rev, lo_open=True)
        check_int("search_bins", search_bins, 0)
        return np.array([spec.amplitude_at(o, search_bins).amplitude for spec in self._spectra])

    def order_cut_at(self, order: float, speeds_rpm, search_bins: int = 2) -> np.ndarray:
        """Order cut of ``order`` [-] interpolated linearly at ``speeds_rpm`` [1/min] (NaN outside the slices'
        speeds) [unit]."""
        sp = np.asarray(speeds_rpm, float)
        a = self.order_cut(order, search_bins)
        i = np.argsort(self.speed_rpm)
        return np.interp(sp, self.speed_rpm[i], a[i], left=np.nan, right=np.nan)

    def as_dict(self, orders=None) -> dict:
        """JSON-able summary: ``speed_rpm``, ``time_s`` and the order cuts {label: amplitudes} of ``orders``
        (default the GMF harmonics 1–4, labelled ``1xGMF`` …; other orders labelled ``order <o>``)."""
        cuts = {}
        if orders is None:
            orders = {f"{h}xGMF": h * self.gmf_order for h in GMF_HARMONICS} if self.gmf_order else {}
        elif not isinstance(orders, dict):
            orders = {f"order {o:g}": float(o) for o in orders}
        for lab, o in orders.items():
            if o < 0.5 * self.samples_per_rev:
                cuts[lab] = self.order_cut(o).tolist()
        return dict(channel=self.channel, shaft=self.shaft, unit=self.unit, speed_rpm=self.speed_rpm.tolist(),
                    time_s=self.time_s.tolist(), revs_per_slice=self.revs_per_slice,
                    samples_per_rev=self.samples_per_rev, d_order=self.d_order, gmf_order=self.gmf_order,
                    order_cuts=cuts)


def order_waterfall_arrays(t, x, speed_rad_s, *, revs_per_slice: float = 2.0, overlap: float = 0.75,
                           samples_per_rev: int | None = None, window: str = "hann", t_start_s: float | None = None,
                           t_end_s: float | None = None, channel: str = "", shaft: str = "", unit: str = "",
                           gmf_order: float | None = None) -> OrderWaterfall:
    """Order waterfall of a signal ``x`` [unit] sampled at times ``t`` [s] (uniform) with shaft speed
    ``speed_rad_s`` [rad/s] (same samples; either sense of rotation, never zero in the analysed span).

    Parameters
    ----------
    revs_per_slice : slice length [rev] (order resolution 1/revs_per_slice)
    overlap : slice overlap fraction in [0, 1) [-]
    samples_per_rev : angular sampling [1/rev] (default: as :func:`~gearbox_mbs.post.signal.angular_resample`,
        the power of two nearest the sampling rate over the mean speed)
    window : scipy.signal window of each slice (``hann``; a line's amplitude is refined between bins)
    t_start_s, t_end_s : analysed span [s] (default the whole record)
    channel, shaft, unit, gmf_order : labels kept on the result (see :class:`OrderWaterfall`)
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    sp = np.asarray(speed_rad_s, float)
    if t.ndim != 1 or t.size < 8:
        raise ParameterError("t", f"array of shape {t.shape}", "must be 1-D with at least 8 samples")
    if x.shape != t.shape or sp.shape != t.shape:
        raise ParameterError("x / speed_rad_s", f"shapes {x.shape} / {sp.shape}", f"must be sampled like t {t.shape}")
    dt = np.diff(t)
    if np.min(dt) <= 0 or np.ptp(dt) > 1e-6 * np.mean(dt):
        raise ParameterError("t", f"steps {np.min(dt):g} … {np.max(dt):g} s", "must be uniformly increasing")
    keep = np.ones(t.size, bool)
    if t_start_s is not None:
        keep &= t >= check_real("t_start_s", t_start_s, unit="s") - 1e-12
    if t_end_s is not None:
        keep &= t <= check_real("t_end_s", t_end_s, unit="s") + 1e-12
    t, x, sp = t[keep], x[keep], sp[keep]
    if t.size < 8:
        raise ParameterError("t_start_s / t_end_s", f"{t_start_s} / {t_end_s}", "must leave at least 8 samples")
    fs = 1.0 / float(np.mean(np.diff(t)))
    revs = check_real("revs_per_slice", revs_per_slice, 0.0, 1e6, lo_open=True, unit="rev")
    ov = check_real("overlap", overlap, 0.0, 1.0, hi_open=True)
    f_hz = np.abs(sp) / (2 * math.pi)
    ang, xa, spr = sig.angular_resample(x, fs, f_hz, samples_per_rev=samples_per_rev, t0_s=float(t[0]))
    # time and speed at every angular sample (θ as angular_resample integrates it)
    theta = sig.shaft_angle(f_hz, fs)
    t_ang = np.interp(ang, theta, t)
    f_ang = np.interp(t_ang, t, f_hz)
    nseg = int(round(revs * spr))
    if nseg < 8 or nseg > xa.size:
        raise ParameterError("revs_per_slice", revs, f"must give 8 … {xa.size} samples per slice "
                             f"({xa.size / spr:.4g} rev analysed at {spr} samples/rev)")
    hop = max(1, int(round(nseg * (1.0 - ov))))
    # the slice window's weights (as amplitude_spectrum applies it) for the slice speed
    try:
        w = np.asarray(scipy.signal.get_window(window, nseg, fftbins=True), dtype=float)
    except (ValueError, TypeError) as err:
        raise ParameterError("window", window, f"must be a scipy.signal window name ({err})") from None
    speeds, times, rows, spectra = [], [], [], []
    for s in range(0, xa.size - nseg + 1, hop):
        spec = sig.order_spectrum(xa[s:s + nseg], spr, window, whole_revs=False)
        speeds.append(60.0 * float(np.sum(w * f_ang[s:s + nseg]) / np.sum(w)))
        times.append(float(np.interp(ang[s] + 0.5 * (nseg - 1) / spr, ang, t_ang)))
        rows.append(spec.amplitude)
        spectra.append(spec)
    return OrderWaterfall(np.array(speeds), np.array(times), spectra[0].frequency_hz.copy(), np.array(rows),
                          float(nseg / spr), int(spr), channel, shaft, unit, gmf_order, str(window), spectra)


def gmf_order(metadata: dict, shaft: str) -> float | None:
    """Mesh order of ``shaft`` [-] (mesh frequency over the shaft's rotation frequency at the scenario's speed)
    from a results file's metadata, or None when the metadata do not say."""
    info = RunInfo.from_metadata(metadata)
    f_shaft = info.shaft_frequency_hz(shaft)
    return info.mesh_frequency_hz / f_shaft if info.mesh_frequency_hz and f_shaft else None


def _drive_shaft(res) -> str:
    ratios = res.info.shaft_speed_ratios
    names = [k[len("speed."):] for k in res.channels if k.startswith("speed.")]
    for n in names:
        if n in ratios and abs(ratios[n]) == 1.0:
            return n
    if names:
        return names[0]
    raise ParameterError("shaft", None, "needs a speed.<shaft> channel in the results (none found)")


def order_waterfall(res, channel: str, shaft: str | None = None, *, t_start_s: float | None = None,
                    **options) -> OrderWaterfall:
    """Order waterfall of ``res[channel]`` against the speed of ``shaft`` (the ``speed.<shaft>`` channel
    [rad/s]; default the drive shaft, speed ratio 1) of a :class:`~gearbox_mbs.post.results.Results`.

    ``t_start_s`` [s] skips the start (e.g. the load ramp; default the whole record); ``options`` as
    :func:`order_waterfall_arrays` (``revs_per_slice``, ``overlap``, ``samples_per_rev``, ``window``, ``t_end_s``).
    The mesh order of the shaft comes from the metadata (:func:`gmf_order`).
    """
    shaft = _drive_shaft(res) if shaft is None else str(shaft)
    key = f"speed.{shaft}"
    if key not in res.channels:
        names = sorted(k[len("speed."):] for k in res.channels if k.startswith("speed."))
        raise ParameterError("shaft", shaft, f"must be one of the results' shafts ({', '.join(names) or 'none'})")
    if channel not in res.channels:
        raise ParameterError("channel", channel, f"must be a channel of the results ({len(res.channels)} "
                             f"channels, e.g. {', '.join(sorted(res.channels)[:4])})")
    return order_waterfall_arrays(res.time, res[channel], res[key], t_start_s=t_start_s, channel=channel,
                                  shaft=shaft, unit=res.unit(channel), gmf_order=gmf_order(res.metadata, shaft),
                                  **options)


def _gmf_marks(ax, wf: OrderWaterfall, omax: float, vertical: bool = True) -> None:
    if not wf.gmf_order:
        return
    for h in GMF_HARMONICS:
        o = h * wf.gmf_order
        if o <= omax:
            ax.axvline(o, color="w", lw=0.8, ls="--", alpha=0.8)
            ax.text(o, 1.0, f" {h}xGMF", transform=ax.get_xaxis_transform(), rotation=90, va="top", ha="left",
                    color="w", fontsize=8)


def waterfall_figure(wf: OrderWaterfall, *, order_max: float | None = None, db_range: float = 60.0, ax=None):
    """Colour map of the order waterfall (order against speed, amplitude in dB re 1 unit) with the GMF orders
    1–4 marked → matplotlib Figure. ``order_max`` [-] default: 4.5 × the GMF order (or the whole axis);
    ``db_range`` [dB] shown below the largest value."""
    import matplotlib.pyplot as plt

    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7.5, 4.8))
    omax = order_max if order_max is not None else (4.5 * wf.gmf_order if wf.gmf_order else wf.order[-1])
    omax = min(float(omax), float(wf.order[-1]))
    m = wf.order <= omax
    a = 20 * np.log10(np.maximum(wf.amplitude[:, m], 1e-300))
    a = np.maximum(a, a.max() - db_range)
    i = np.argsort(wf.speed_rpm)
    pm = ax.pcolormesh(wf.order[m], wf.speed_rpm[i], a[i], shading="nearest", cmap="viridis")
    _gmf_marks(ax, wf, omax)
    ax.set_xlim(0, omax)
    ax.set_xlabel(f"order of shaft '{wf.shaft}' [-]" if wf.shaft else "order [-]")
    ax.set_ylabel("shaft speed [1/min]")
    ax.set_title(f"{wf.channel}: order waterfall ({wf.revs_per_slice:.3g} rev per slice)", fontsize=10)
    unit = wf.unit or "unit"
    fig.colorbar(pm, ax=ax, label=f"amplitude [dB re 1 {unit}]")
    return fig


def order_cuts_figure(wf: OrderWaterfall, harmonics=GMF_HARMONICS, reference: dict | None = None, ax=None):
    """Order cuts of the GMF harmonics ``harmonics`` against speed → matplotlib Figure; ``reference``
    {label: (speed_rpm, amplitude)} drawn as lines beside them (e.g. a harmonic sweep: labels ``1xGMF`` …)."""
    import matplotlib.pyplot as plt

    if not wf.gmf_order:
        raise ParameterError("wf.gmf_order", None, "is needed for the GMF order cuts (results metadata)")
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7.5, 4.5))
    i = np.argsort(wf.speed_rpm)
    for k, h in enumerate(harmonics):
        o = h * wf.gmf_order
        if o >= 0.5 * wf.samples_per_rev:
            continue
        lab = f"{h}xGMF"
        ax.semilogy(wf.speed_rpm[i], wf.order_cut(o)[i], ".", color=f"C{k}", ms=4, label=f"{lab} run-up")
        if reference and lab in reference:
            s, a = reference[lab]
            ax.semilogy(s, a, "-", color=f"C{k}", lw=1.2, label=f"{lab} harmonic")
    ax.set_xlabel("shaft speed [1/min]")
    ax.set_ylabel(f"amplitude [{wf.unit}]" if wf.unit else "amplitude")
    ax.set_title(f"{wf.channel}: GMF order cuts", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return fig
