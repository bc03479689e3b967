"""Figures of results (matplotlib; functions return figures and never call ``show``)."""

from __future__ import annotations

from gearbox_mbs.post import signal as sig
from gearbox_mbs.post.run_info import operating_point


def results_spectra_figure(results, channels, *, labels=None, fmax_hz: float | None = None, n_peaks: int = 12,
                           time_trace: bool = False, ax=None, unit: str = "", title: str = ""):
    """Steady-state amplitude spectra of result channels with gear-line labels (1xGMF, 1xGMF+1xf2, …).

    Parameters
    ----------
    results : :class:`~gearbox_mbs.post.results.Results` (its metadata gives GMF, shaft frequencies [Hz] and the
        start of the steady-state window [s])
    channels : channel names, e.g. ``["mesh_force.pinion-gear.L", "mesh_force.pinion-gear.R"]``
    labels : legend entries (default: the channel names)
    fmax_hz : upper frequency of the plot [Hz] (default 3 × GMF)
    time_trace : add a panel with the time histories above the spectra
    ax : axes to draw the spectra into (overlay several results); ``None`` = a new figure
    unit : unit of the channels for the axis label
    """
    import matplotlib.pyplot as plt

    op = operating_point(results.metadata)
    gmf = op.get("mesh_frequency_hz")
    t0 = op.get("t_steady_s", results.time[0])
    fs = 1.0 / (results.time[1] - results.time[0])
    if ax is None and time_trace:
        fig, (ax_t, ax) = plt.subplots(2, 1, figsize=(9, 7))
    elif ax is None:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        ax_t = None
    else:
        fig, ax_t = ax.figure, None
    for name, label in zip(channels, labels or channels):
        x = results[name]
        spec = sig.amplitude_spectrum(sig.steady_window(x, fs, t0, t0_s=results.time[0]), fs)
        peaks = sig.label_peaks(sig.find_peaks(spec, n_peaks=n_peaks), gmf, op.get("shaft_frequencies_hz"),
                                df_hz=spec.df_hz) if gmf else ()
        sig.spectrum_figure(spec, peaks, unit=unit, fmax_hz=fmax_hz or (3 * gmf if gmf else None), ax=ax,
                            label=label, title=title)
        if ax_t is not None:
            ax_t.plot(results.time, x, lw=0.7, label=label)
    if ax_t is not None:
        ax_t.set_xlabel("time [s]")
        ax_t.set_ylabel(f"[{unit}]" if unit else "")
        ax_t.legend()
    ax.legend()
    return fig


def results_time_figure(results, channels, *, labels=None, t_start: float | None = None, t_end: float | None = None,
                        ax=None, unit: str = "", title: str = ""):
    """Time histories of result channels (one axis; overlay several results through ``ax``).

    Parameters
    ----------
    results : :class:`~gearbox_mbs.post.results.Results`
    channels : channel names; labels : legend entries (default: the channel names)
    t_start, t_end : time range shown [s] (default: the whole run)
    ax : axes to draw into; ``None`` = a new figure
    unit : unit of the channels for the axis label
    """
    import matplotlib.pyplot as plt

    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(9, 4.5))
    mask = results.window(results.time[0] if t_start is None else t_start, t_end)
    for name, label in zip(channels, labels or channels):
        ax.plot(results.time[mask], results[name][mask], lw=0.7, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"[{unit}]" if unit else "")
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig
