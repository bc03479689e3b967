"""Simulated vs measured spectra: line-by-line matching, normalisation, overlay figure and table.

:func:`compare_signals` takes two :class:`~gearbox_mbs.field_data.MeasuredSignal` (the simulated one usually
read from a results file), cuts both to their steady state, computes window-corrected amplitude spectra,
finds and labels the lines (:mod:`gearbox_mbs.signal`) and pairs them: first by equal gear-line label
(``1xGMF`` with ``1xGMF`` — so two operating points can be compared), then the rest by nearest frequency.
Each pair gives the frequency error [Hz, %] and the level difference 20·log10(A_sim/A_meas) [dB].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from gearbox_mbs import signal as sig
from gearbox_mbs.errors import ParameterError, check_choice, check_real
from gearbox_mbs.field_data import MeasuredSignal

__all__ = ["LineMatch", "SpectrumComparison", "match_peaks", "normalisation_factor", "compare_signals",
           "NORMALISE_MODES"]

NORMALISE_MODES = ("none", "gmf", "rms")


@dataclass(frozen=True)
class LineMatch:
    """One row of the comparison: a simulated line, a measured line, or both.

    Attributes
    ----------
    label : str or None
        Gear-line label (of the simulated line if both exist and differ).
    sim_frequency_hz, meas_frequency_hz : float [Hz] or None
    sim_amplitude, meas_amplitude : float [unit, or -/unit after normalisation] or None
    """

    label: str | None
    sim_frequency_hz: float | None
    sim_amplitude: float | None
    meas_frequency_hz: float | None
    meas_amplitude: float | None
    meas_label: str | None = None

    @property
    def matched(self) -> bool:
        return self.sim_frequency_hz is not None and self.meas_frequency_hz is not None

    @property
    def frequency_error_hz(self) -> float | None:
        """f_sim − f_meas [Hz]."""
        return self.sim_frequency_hz - self.meas_frequency_hz if self.matched else None

    @property
    def frequency_error_pct(self) -> float | None:
        """100·(f_sim − f_meas)/f_meas [%]."""
        return 100.0 * self.frequency_error_hz / self.meas_frequency_hz if self.matched else None

    @property
    def level_difference_db(self) -> float | None:
        """20·log10(A_sim / A_meas) [dB] (positive: the simulation is louder)."""
        if not self.matched or self.sim_amplitude <= 0 or self.meas_amplitude <= 0:
            return None
        return float(20.0 * np.log10(self.sim_amplitude / self.meas_amplitude))

    def row(self) -> dict:
        return {"label": self.label, "sim_frequency_hz": self.sim_frequency_hz,
                "sim_amplitude": self.sim_amplitude, "meas_frequency_hz": self.meas_frequency_hz,
                "meas_amplitude": self.meas_amplitude, "meas_label": self.meas_label,
                "frequency_error_hz": self.frequency_error_hz, "frequency_error_pct": self.frequency_error_pct,
                "level_difference_db": self.level_difference_db, "matched": self.matched}


def match_peaks(sim_peaks: Sequence[sig.Peak], meas_peaks: Sequence[sig.Peak], *, tol_hz: float | None = None,
                rel_tol: float = 0.005, min_tol_hz: float = 0.0, by_label: bool = True) -> list[LineMatch]:
    """Pair simulated and measured lines.

    Parameters
    ----------
    sim_peaks, meas_peaks : sequence of Peak
        Lines of either spectrum (labelled or not).
    tol_hz : float [Hz], optional
        Largest frequency distance of a pair matched by frequency; default ``max(rel_tol·f, min_tol_hz)``.
    rel_tol : float [-]
        Relative tolerance used when ``tol_hz`` is None.
    min_tol_hz : float [Hz]
        Lower bound of the default tolerance (e.g. two bins of the coarser spectrum).
    by_label : bool
        First pair lines with the same gear-line label regardless of their frequency distance.

    Returns
    -------
    list of LineMatch, sorted by frequency (matched rows, then lines found in one spectrum only).
    """
    sim = list(sim_peaks)
    meas = list(meas_peaks)
    used_s, used_m = set(), set()
    out: list[LineMatch] = []
    strongest_first = sorted(enumerate(sim), key=lambda ip: -ip[1].amplitude)
    if by_label:
        for i, p in strongest_first:
            if p.label is None or i in used_s:
                continue
            cand = [j for j, q in enumerate(meas) if q.label == p.label and j not in used_m]
            if cand:
                j = max(cand, key=lambda jj: meas[jj].amplitude)
                used_s.add(i), used_m.add(j)
                q = meas[j]
                out.append(LineMatch(p.label, p.frequency_hz, p.amplitude, q.frequency_hz, q.amplitude, q.label))
    for i, p in strongest_first:
        if i in used_s:
            continue
        tol = float(tol_hz) if tol_hz is not None else max(rel_tol * p.frequency_hz, min_tol_hz)
        cand = [(abs(q.frequency_hz - p.frequency_hz), j) for j, q in enumerate(meas)
                if j not in used_m and abs(q.frequency_hz - p.frequency_hz) <= tol]
        if cand:
            _, j = min(cand)
            used_s.add(i), used_m.add(j)
            q = meas[j]
            out.append(LineMatch(p.label or q.label, p.frequency_hz, p.amplitude, q.frequency_hz, q.amplitude,
                                 q.label))
    for i, p in enumerate(sim):
        if i not in used_s:
            out.append(LineMatch(p.label, p.frequency_hz, p.amplitude, None, None, None))
    for j, q in enumerate(meas):
        if j not in used_m:
            out.append(LineMatch(q.label, None, None, q.frequency_hz, q.amplitude, q.label))

    def key(m: LineMatch):
        return (not m.matched, m.sim_frequency_hz if m.sim_frequency_hz is not None else m.meas_frequency_hz)
    return sorted(out, key=key)


def normalisation_factor(x, spec: sig.Spectrum, mode: str, *, mesh_frequency_hz: float | None = None,
                         peaks: Sequence[sig.Peak] = ()) -> float:
    """Divisor that normalises a spectrum.

    Parameters
    ----------
    x : array [unit]
        The analysed (steady-state) signal.
    spec : Spectrum
        Its amplitude spectrum.
    mode : {"none", "gmf", "rms"}
        ``gmf``: amplitude of the 1×GMF line (labelled peak, else the largest bin within ±1 % of
        ``mesh_frequency_hz``, refined); ``rms``: RMS of the mean-free signal; ``none``: 1.
    mesh_frequency_hz : float [Hz]
        Needed for ``gmf``.
    peaks : sequence of Peak
        Labelled lines of ``spec``.
    """
    check_choice("normalise", mode, NORMALISE_MODES)
    if mode == "none":
        return 1.0
    if mode == "rms":
        xv = np.asarray(x, float)
        r = float(np.sqrt(np.mean((xv - xv.mean()) ** 2)))
        if r <= 0:
            raise ParameterError("normalise", mode, "needs a signal with nonzero RMS")
        return r
    if mesh_frequency_hz is None:
        raise ParameterError("normalise", mode, "'gmf' needs the mesh frequency (--teeth Z --speed-rpm N)")
    lab = [p for p in peaks if p.label == "1xGMF"]
    if lab:
        a = max(p.amplitude for p in lab)
    else:
        nb = max(2, int(np.ceil(0.01 * mesh_frequency_hz / spec.df_hz)))
        a = spec.amplitude_at(mesh_frequency_hz, search_bins=nb).amplitude
    if a <= 0:
        raise ParameterError("normalise", mode, "the spectrum has no line at the mesh frequency")
    return float(a)


@dataclass(frozen=True)
class SpectrumComparison:
    """Result of :func:`compare_signals`.

    Attributes
    ----------
    sim_spectrum, meas_spectrum : Spectrum
        Amplitude spectra (not normalised).
    sim_peaks, meas_peaks : list of Peak
        Labelled lines, normalised.
    matches : list of LineMatch
        Rows of the table (normalised amplitudes).
    normalise : str
        "none", "gmf" or "rms".
    sim_scale, meas_scale : float [unit]
        Divisors applied to the amplitudes.
    sim_name, meas_name, sim_unit, meas_unit : str
    """

    sim_spectrum: sig.Spectrum
    meas_spectrum: sig.Spectrum
    sim_peaks: list
    meas_peaks: list
    matches: list
    normalise: str
    sim_scale: float
    meas_scale: float
    sim_name: str = ""
    meas_name: str = ""
    sim_unit: str = ""
    meas_unit: str = ""
    mesh_frequency_hz: float | None = field(default=None)

    def rows(self) -> list[dict]:
        """Table rows (dicts with the :meth:`LineMatch.row` keys)."""
        return [m.row() for m in self.matches]

    def summary(self) -> dict:
        """Matched-line statistics: count, RMS level difference [dB], largest |frequency error| [Hz]."""
        mm = [m for m in self.matches if m.matched]
        db = [m.level_difference_db for m in mm if m.level_difference_db is not None]
        return {"n_sim_lines": len(self.sim_peaks), "n_meas_lines": len(self.meas_peaks), "n_matched": len(mm),
                "rms_level_difference_db": float(np.sqrt(np.mean(np.square(db)))) if db else None,
                "max_abs_frequency_error_hz": max((abs(m.frequency_error_hz) for m in mm), default=None),
                "normalise": self.normalise, "sim_scale": self.sim_scale, "meas_scale": self.meas_scale}

    def figure(self, *, db: bool = True, fmax_hz: float | None = None):
        """Overlay of both (normalised) spectra with the matched lines marked → matplotlib Figure."""
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(9, 4.8))
        unit = "-" if self.normalise != "none" else (self.sim_unit or self.meas_unit)

        def lv(a):
            return 20 * np.log10(np.maximum(a, 1e-300)) if db else a
        for spec, scale, name, c in ((self.meas_spectrum, self.meas_scale, f"measured {self.meas_name}", "C0"),
                                     (self.sim_spectrum, self.sim_scale, f"simulated {self.sim_name}", "C1")):
            ax.plot(spec.frequency_hz, lv(spec.amplitude / scale), lw=0.8, color=c, label=name, alpha=0.85)
        for m in self.matches:
            if m.matched:
                ax.plot([m.meas_frequency_hz], [lv(m.meas_amplitude)], "o", ms=4, mfc="none", color="C0")
                ax.plot([m.sim_frequency_hz], [lv(m.sim_amplitude)], "x", ms=5, color="C1")
                if m.label:
                    y = max(lv(m.sim_amplitude), lv(m.meas_amplitude))
                    ax.annotate(m.label, (m.sim_frequency_hz, y), textcoords="offset points", xytext=(0, 5),
                                ha="center", rotation=90, fontsize=7)
        nyq = min(self.sim_spectrum.frequency_hz[-1], self.meas_spectrum.frequency_hz[-1])
        f_lines = [f for m in self.matches for f in (m.sim_frequency_hz, m.meas_frequency_hz) if f is not None]
        fmax = fmax_hz or (min(nyq, 1.25 * max(f_lines)) if f_lines else nyq)
        ax.set_xlim(0, fmax)
        if db:
            top = max(np.max(lv(self.sim_spectrum.amplitude / self.sim_scale)),
                      np.max(lv(self.meas_spectrum.amplitude / self.meas_scale)))
            ax.set_ylim(top - 100, top + 15)
        ref = {"none": f"1 {unit}" if unit else "1", "gmf": "the 1xGMF line", "rms": "the RMS"}[self.normalise]
        ax.set_ylabel(f"amplitude [dB re {ref}]" if db else
                      (f"amplitude [{unit}]" if self.normalise == "none" else f"amplitude / {ref}"))
        ax.set_xlabel("frequency [Hz]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        return fig


def compare_signals(sim: MeasuredSignal, meas: MeasuredSignal, *, mesh_frequency_hz: float | None = None,
                    shaft_frequencies_hz: Mapping[str, float] | None = None,
                    meas_mesh_frequency_hz: float | None = None,
                    meas_shaft_frequencies_hz: Mapping[str, float] | None = None,
                    t_start_s: float = 0.0, meas_t_start_s: float = 0.0, normalise: str = "none",
                    window: str = "hann", n_peaks: int = 20, threshold_db: float = 40.0,
                    fmax_hz: float | None = None, tol_hz: float | None = None) -> SpectrumComparison:
    """Compare the spectra of a simulated and a measured signal line by line.

    Parameters
    ----------
    sim, meas : MeasuredSignal
        Simulated and measured channel (same physical quantity and unit, or normalise).
    mesh_frequency_hz : float [Hz], optional
        GMF of the simulation (labels the lines).
    shaft_frequencies_hz : mapping name → [Hz], optional
        Shaft frequencies of the simulation.
    meas_mesh_frequency_hz, meas_shaft_frequencies_hz : optional
        Same for the measurement if it ran at another speed (default: those of the simulation).
    t_start_s, meas_t_start_s : float [s]
        Start of the steady state in either record (absolute time of the file).
    normalise : {"none", "gmf", "rms"}
        Amplitude normalisation applied to each spectrum separately.
    window : str
        scipy.signal window.
    n_peaks : int
        Lines kept per spectrum [-].
    threshold_db : float [dB]
        Lines more than this below the largest one are ignored.
    fmax_hz : float [Hz], optional
        Upper frequency of the comparison (default: the lower Nyquist frequency).
    tol_hz : float [Hz], optional
        Frequency tolerance for matching unlabelled lines (default 0.5 % of the frequency, at least two
        bins of the coarser spectrum).
    """
    check_choice("normalise", normalise, NORMALISE_MODES)
    mf_m = meas_mesh_frequency_hz if meas_mesh_frequency_hz is not None else mesh_frequency_hz
    sh_m = meas_shaft_frequencies_hz if meas_shaft_frequencies_hz is not None else shaft_frequencies_hz
    fmax = min(sim.fs_hz, meas.fs_hz) / 2
    if fmax_hz is not None:
        fmax = min(fmax, check_real("fmax_hz", fmax_hz, 0.0, lo_open=True, unit="Hz"))
    if tol_hz is not None:
        tol_hz = check_real("tol_hz", tol_hz, 0.0, unit="Hz")

    def analyse(s: MeasuredSignal, t0, gmf, shafts):
        x = sig.steady_window(s.values, s.fs_hz, t0, t0_s=s.t0_s)
        spec = sig.amplitude_spectrum(x, s.fs_hz, window)
        pk = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax)
        if gmf is not None or shafts:
            pk = sig.label_peaks(pk, gmf, shafts, df_hz=spec.df_hz)
        scale = normalisation_factor(x, spec, normalise, mesh_frequency_hz=gmf, peaks=pk)
        pk = [sig.Peak(p.frequency_hz, p.amplitude / scale, p.phase_rad, p.label, p.bin) for p in pk]
        return spec, pk, scale

    s_spec, s_pk, s_scale = analyse(sim, t_start_s, mesh_frequency_hz, shaft_frequencies_hz)
    m_spec, m_pk, m_scale = analyse(meas, meas_t_start_s, mf_m, sh_m)
    matches = match_peaks(s_pk, m_pk, tol_hz=tol_hz, min_tol_hz=2.0 * max(s_spec.df_hz, m_spec.df_hz))
    return SpectrumComparison(s_spec, m_spec, s_pk, m_pk, matches, normalise, s_scale, m_scale, sim.name,
                              meas.name, sim.unit, meas.unit, mesh_frequency_hz)

