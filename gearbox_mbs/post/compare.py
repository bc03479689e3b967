"""Simulated vs measured spectra: gear line by gear line, by order, with units and quantities checked.

:func:`compare_signals` takes two :class:`~gearbox_mbs.post.field_data.MeasuredSignal` (the simulated one usually
read from a results file) and analyses each *on its own terms*: its own steady-state window, its own
operating point (GMF and shaft frequencies — two rigs may differ in teeth and speed) and, after converting
known units to SI (mm/s² → m/s², kN → N …), the same quantity on both sides (a force is not compared with an
acceleration unless asked for). With a GMF, each side's gear lines are fitted together by least squares
(:func:`gearbox_mbs.post.signal.fit_gear_lines`: no leakage between neighbouring lines) up to the same mesh order,
and the lines are paired by label (``1xGMF`` with ``1xGMF``, ``1xGMF-1xf2`` with ``1xGMF-1xf2`` whatever the
speeds); the largest peaks the gear lines do not explain are paired by order f/GMF (by frequency without a
GMF) and never with a gear line of another label. Each pair gives the frequency and order errors and the
level difference 20·log10(A_sim/A_meas) [dB]. A file compared with itself gives identical rows and 0 dB.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from gearbox_mbs.post import signal as sig
from gearbox_mbs.errors import ParameterError, check_choice, check_real
from gearbox_mbs.post.field_data import MeasuredSignal, to_si

__all__ = ["LineMatch", "SpectrumComparison", "match_peaks", "normalisation_factor", "compare_signals",
           "NORMALISE_MODES", "check_quantities"]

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
    meas_label : str or None
    sim_order, meas_order : float [-] or None
        Frequency over that side's own GMF.
    sim_snr_db, meas_snr_db : float [dB] or None
        Line over its local noise floor (gear lines only).
    below_floor : bool
        On either side the line is within :data:`gearbox_mbs.post.signal.FLOOR_MARGIN_DB` of its noise floor (a
        noise-level value there, not a line).
    """

    label: str | None
    sim_frequency_hz: float | None
    sim_amplitude: float | None
    meas_frequency_hz: float | None
    meas_amplitude: float | None
    meas_label: str | None = None
    sim_order: float | None = None
    meas_order: float | None = None
    sim_snr_db: float | None = None
    meas_snr_db: float | None = None
    below_floor: bool = False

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
    def order_error(self) -> float | None:
        """o_sim − o_meas [-] (orders of each side's own GMF)."""
        if self.sim_order is None or self.meas_order is None:
            return None
        return self.sim_order - self.meas_order

    @property
    def level_difference_db(self) -> float | None:
        """20·log10(A_sim / A_meas) [dB] (positive: the simulation is louder)."""
        if not self.matched or not self.sim_amplitude > 0 or not self.meas_amplitude > 0:
            return None
        return float(20.0 * np.log10(self.sim_amplitude / self.meas_amplitude))

    def row(self) -> dict:
        return {"label": self.label, "sim_frequency_hz": self.sim_frequency_hz,
                "sim_amplitude": self.sim_amplitude, "meas_frequency_hz": self.meas_frequency_hz,
                "meas_amplitude": self.meas_amplitude, "meas_label": self.meas_label,
                "frequency_error_hz": self.frequency_error_hz, "frequency_error_pct": self.frequency_error_pct,
                "sim_order": self.sim_order, "meas_order": self.meas_order, "order_error": self.order_error,
                "level_difference_db": self.level_difference_db, "sim_snr_db": self.sim_snr_db,
                "meas_snr_db": self.meas_snr_db, "below_floor": self.below_floor, "matched": self.matched}


def _order(f, ref):
    return None if f is None or ref is None else f / ref


def match_peaks(sim_peaks: Sequence[sig.Peak], meas_peaks: Sequence[sig.Peak], *, tol_hz: float | None = None,
                rel_tol: float = 0.005, min_tol_hz: float = 0.0, by_label: bool = True,
                sim_ref_hz: float | None = None, meas_ref_hz: float | None = None) -> list[LineMatch]:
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
    sim_ref_hz, meas_ref_hz : float [Hz], optional
        Each side's GMF: the remaining lines are then paired by order f/GMF (tolerances scaled by the
        simulated GMF), so two rigs at different speeds or with different teeth compare line for line.

    Lines that both carry (different) labels are never paired.

    Returns
    -------
    list of LineMatch, sorted by frequency (matched rows, then lines found in one spectrum only).
    """
    sim = list(sim_peaks)
    meas = list(meas_peaks)
    by_order = sim_ref_hz is not None and meas_ref_hz is not None
    s_ref, m_ref = (sim_ref_hz, meas_ref_hz) if by_order else (None, None)
    used_s, used_m = set(), set()
    out: list[LineMatch] = []

    def pair(p, q):
        return LineMatch(p.label or q.label, p.frequency_hz, p.amplitude, q.frequency_hz, q.amplitude, q.label,
                         _order(p.frequency_hz, s_ref), _order(q.frequency_hz, m_ref))
    strongest_first = sorted(enumerate(sim), key=lambda ip: -ip[1].amplitude)
    if by_label:
        for i, p in strongest_first:
            if p.label is None or i in used_s:
                continue
            cand = [j for j, q in enumerate(meas) if q.label == p.label and j not in used_m]
            if cand:
                j = max(cand, key=lambda jj: meas[jj].amplitude)
                used_s.add(i), used_m.add(j)
                out.append(pair(p, meas[j]))
    for i, p in strongest_first:
        if i in used_s:
            continue
        tol = float(tol_hz) if tol_hz is not None else max(rel_tol * p.frequency_hz, min_tol_hz)
        if by_order:
            dist = [(abs(q.frequency_hz / m_ref - p.frequency_hz / s_ref) * s_ref, j) for j, q in enumerate(meas)]
        else:
            dist = [(abs(q.frequency_hz - p.frequency_hz), j) for j, q in enumerate(meas)]
        cand = [(d, j) for d, j in dist if j not in used_m and d <= tol
                and not (p.label and meas[j].label and p.label != meas[j].label)]
        if cand:
            _, j = min(cand)
            used_s.add(i), used_m.add(j)
            out.append(pair(p, meas[j]))
    for i, p in enumerate(sim):
        if i not in used_s:
            out.append(LineMatch(p.label, p.frequency_hz, p.amplitude, None, None, None, _order(p.frequency_hz, s_ref)))
    for j, q in enumerate(meas):
        if j not in used_m:
            out.append(LineMatch(q.label, None, None, q.frequency_hz, q.amplitude, q.label, None,
                                 _order(q.frequency_hz, m_ref)))

    def key(m: LineMatch):
        return (not m.matched, m.sim_frequency_hz if m.sim_frequency_hz is not None else m.meas_frequency_hz)
    return sorted(out, key=key)


def normalisation_factor(x, spec: sig.Spectrum, mode: str, *, mesh_frequency_hz: float | None = None,
                         peaks: Sequence[sig.Peak] = (), lines: sig.LineFit | None = None) -> float:
    """Divisor that normalises a spectrum.

    Parameters
    ----------
    x : array [unit]
        The analysed (steady-state) signal.
    spec : Spectrum
        Its amplitude spectrum.
    mode : {"none", "gmf", "rms"}
        ``gmf``: amplitude of the 1×GMF line (of the line fit ``lines`` if given, else the labelled peak,
        else the largest bin within ±1 % of ``mesh_frequency_hz``, refined); ``rms``: RMS of the mean-free
        signal; ``none``: 1.
    mesh_frequency_hz : float [Hz]
        Needed for ``gmf``.
    peaks : sequence of Peak
        Labelled lines of ``spec``.
    lines : LineFit, optional
        Least-squares gear lines of ``x``.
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
    if lines is not None and "1xGMF" in lines.labels:
        a = lines.amplitude_of("1xGMF")
    elif lab:
        a = max(p.amplitude for p in lab)
    else:
        nb = max(2, int(np.ceil(0.01 * mesh_frequency_hz / spec.df_hz)))
        a = spec.amplitude_at(mesh_frequency_hz, search_bins=nb).amplitude
    if not a > 0:
        raise ParameterError("normalise", mode, "the spectrum has no line at the mesh frequency")
    return float(a)


def check_quantities(sim: MeasuredSignal, meas: MeasuredSignal, *, allow_mixed: bool = False) -> list[str]:
    """Refuse to compare two known, different quantities (a force with an acceleration) unless
    ``allow_mixed``; → notices (unknown units, mixed quantities allowed)."""
    qs, qm = sim.quantity, meas.quantity
    if qs and qm and qs != qm:
        if not allow_mixed:
            raise ParameterError("quantities", f"{sim.name} [{sim.unit or qs}] vs {meas.name} [{meas.unit or qm}]",
                                 f"a {qs} is not compared with a {qm}: choose channels of one quantity, or allow "
                                 "it explicitly (--allow-mixed-quantities) and normalise (--normalise gmf)")
        return [f"comparing a {qs} ({sim.name}) with a {qm} ({meas.name}), as asked: levels are not comparable, "
                "shapes are"]
    return [f"the unit of {s.name} is not known: its amplitudes are compared as they are"
            for s in (sim, meas) if not s.quantity]


@dataclass(frozen=True)
class SpectrumComparison:
    """Result of :func:`compare_signals`.

    Attributes
    ----------
    sim_spectrum, meas_spectrum : Spectrum
        Amplitude spectra (not normalised).
    sim_peaks, meas_peaks : list of Peak
        Labelled spectral peaks, normalised.
    matches : list of LineMatch
        Rows of the table (normalised amplitudes).
    normalise : str
        "none", "gmf" or "rms".
    sim_scale, meas_scale : float [unit]
        Divisors applied to the amplitudes.
    sim_name, meas_name, sim_unit, meas_unit : str
    mesh_frequency_hz, meas_mesh_frequency_hz : float [Hz] or None
        Each side's GMF.
    sim_lines, meas_lines : LineFit or None
        Each side's least-squares gear lines (not normalised).
    notices : tuple of str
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
    meas_mesh_frequency_hz: float | None = None
    sim_lines: sig.LineFit | None = field(default=None, repr=False)
    meas_lines: sig.LineFit | None = field(default=None, repr=False)
    notices: tuple = ()

    @property
    def by_order(self) -> bool:
        """Both sides have a GMF: lines compared in orders of each side's own GMF."""
        return self.mesh_frequency_hz is not None and self.meas_mesh_frequency_hz is not None

    def rows(self) -> list[dict]:
        """Table rows (dicts with the :meth:`LineMatch.row` keys)."""
        return [m.row() for m in self.matches]

    def summary(self) -> dict:
        """Matched-line statistics: count, RMS level difference [dB] over the lines above the noise floor on
        both sides, largest |frequency error| [Hz] and |order error| [-]."""
        mm = [m for m in self.matches if m.matched]
        db = [m.level_difference_db for m in mm if m.level_difference_db is not None and not m.below_floor]
        oe = [abs(m.order_error) for m in mm if m.order_error is not None]
        return {"n_sim_lines": sum(m.sim_frequency_hz is not None for m in self.matches),
                "n_meas_lines": sum(m.meas_frequency_hz is not None for m in self.matches), "n_matched": len(mm),
                "rms_level_difference_db": float(np.sqrt(np.mean(np.square(db)))) if db else None,
                "max_abs_frequency_error_hz": max((abs(m.frequency_error_hz) for m in mm), default=None),
                "max_abs_order_error": max(oe, default=None), "by_order": self.by_order,
                "normalise": self.normalise, "sim_scale": self.sim_scale, "meas_scale": self.meas_scale}

    def figure(self, *, db: bool = True, fmax_hz: float | None = None, axis: str | None = None):
        """Overlay of both (normalised) spectra with the matched lines marked on the curves → Figure.

        ``axis``: "order" (f/GMF of each side; default when both GMFs are known) or "frequency" [Hz].
        Labels of the strongest matched lines, at most one per label slot, so that they do not overlap.
        """
        import matplotlib.pyplot as plt
        axis = axis or ("order" if self.by_order else "frequency")
        check_choice("axis", axis, ("order", "frequency"))
        if axis == "order" and not self.by_order:
            raise ParameterError("axis", axis, "needs the GMF of both sides")
        fig, ax = plt.subplots(figsize=(10, 5))
        unit = "-" if self.normalise != "none" else (self.sim_unit or self.meas_unit)
        ref_s = self.mesh_frequency_hz if axis == "order" else 1.0
        ref_m = self.meas_mesh_frequency_hz if axis == "order" else 1.0

        def lv(a):
            return 20 * np.log10(np.maximum(a, 1e-300)) if db else a
        curves = {}
        for key, spec, scale, ref, name, c, z in (
                ("sim", self.sim_spectrum, self.sim_scale, ref_s, f"simulated {self.sim_name}", "C1", 1),
                ("meas", self.meas_spectrum, self.meas_scale, ref_m, f"measured {self.meas_name}", "C0", 2)):
            xs, ys = spec.frequency_hz / ref, lv(spec.amplitude / scale)
            curves[key] = (xs, ys)
            ax.plot(xs, ys, lw=0.7, color=c, label=name, alpha=0.8, zorder=z)
        nyq = min(self.sim_spectrum.frequency_hz[-1] / ref_s, self.meas_spectrum.frequency_hz[-1] / ref_m)
        shown = [m for m in self.matches if m.matched]
        xl = [m.sim_frequency_hz / ref_s for m in shown]
        xmax = (fmax_hz / ref_s if fmax_hz else min(nyq, 1.15 * max(xl))) if xl else nyq
        for m in shown:
            for key, f, ref, mk, c in (("meas", m.meas_frequency_hz, ref_m, "o", "C0"),
                                       ("sim", m.sim_frequency_hz, ref_s, "x", "C1")):
                xs, ys = curves[key]
                ax.plot([f / ref], [np.interp(f / ref, xs, ys)], mk, ms=5, mfc="none", color=c, zorder=3)
        sig.annotate_lines(ax, [(m.sim_frequency_hz / ref_s, max(lv(m.sim_amplitude), lv(m.meas_amplitude)), m.label,
                           max(m.sim_amplitude, m.meas_amplitude)) for m in shown if m.label], xmax)
        ax.set_xlim(0, xmax)
        if db:
            top = max(np.max(curves["sim"][1]), np.max(curves["meas"][1]))
            ax.set_ylim(top - 100, top + 20)
        ref = {"none": f"1 {unit}" if unit else "1", "gmf": "the 1xGMF line", "rms": "the RMS"}[self.normalise]
        ax.set_ylabel(f"amplitude [dB re {ref}]" if db else
                      (f"amplitude [{unit}]" if self.normalise == "none" else f"amplitude / {ref}"))
        ax.set_xlabel("order of the mesh frequency f/GMF [-]" if axis == "order" else "frequency [Hz]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        return fig


def _table_peaks(fit: sig.LineFit) -> list[tuple[sig.Peak, float, bool]]:
    """The fitted gear lines as (Peak, SNR [dB], below floor) — only the finite ones."""
    out = []
    for r in fit.rows():
        if np.isfinite(r["amplitude"]):
            out.append((sig.Peak(r["frequency_hz"], r["amplitude"], r["phase_rad"], r["label"]), r["snr_db"],
                        r["below_floor"]))
    return out


def compare_signals(sim: MeasuredSignal, meas: MeasuredSignal, *, mesh_frequency_hz: float | None = None,
                    shaft_frequencies_hz: Mapping[str, float] | None = None,
                    meas_mesh_frequency_hz: float | None = None,
                    meas_shaft_frequencies_hz: Mapping[str, float] | None = None,
                    t_start_s: float = 0.0, meas_t_start_s: float = 0.0, normalise: str = "none",
                    window: str = "hann", n_peaks: int = 20, threshold_db: float = 40.0,
                    fmax_hz: float | None = None, tol_hz: float | None = None,
                    allow_mixed_quantities: bool = False, n_sidebands: int = 3,
                    n_shaft_harmonics: int = 6) -> SpectrumComparison:
    """Compare the spectra of a simulated and a measured signal line by line.

    Parameters
    ----------
    sim, meas : MeasuredSignal
        Simulated and measured channel. Known units are converted to SI; two known, different quantities are
        refused unless ``allow_mixed_quantities``.
    mesh_frequency_hz : float [Hz], optional
        GMF of the simulation (gear-line table and labels).
    shaft_frequencies_hz : mapping name → [Hz], optional
        Shaft frequencies of the simulation.
    meas_mesh_frequency_hz, meas_shaft_frequencies_hz : optional
        Same for the measurement (its own rig and speed; default: those of the simulation, with a notice).
    t_start_s, meas_t_start_s : float [s]
        Start of the steady state in either record (absolute time of the file).
    normalise : {"none", "gmf", "rms"}
        Amplitude normalisation applied to each side separately (gmf: by its own 1×GMF line).
    window : str
        scipy.signal window of the spectra (and of the line fit where it is a cosine-sum window).
    n_peaks : int
        Unexplained lines kept per side [-].
    threshold_db : float [dB]
        Unexplained lines more than this below the largest one are ignored.
    fmax_hz : float [Hz], optional
        Upper frequency of the comparison (default: the lower Nyquist frequency); by order, the same mesh order
        on both sides.
    tol_hz : float [Hz], optional
        Tolerance for pairing unexplained lines (default 0.5 % of the frequency, at least two bins of the coarser
        spectrum; by order in units of the simulated GMF).
    allow_mixed_quantities : bool
        Compare e.g. a force with an acceleration anyway.
    n_sidebands, n_shaft_harmonics : int
        Extent of the gear-line table (:func:`gearbox_mbs.post.signal.gear_lines`).
    """
    check_choice("normalise", normalise, NORMALISE_MODES)
    notices = list(check_quantities(sim, meas, allow_mixed=allow_mixed_quantities))
    sim, meas = to_si(sim), to_si(meas)
    notices += [n for s in (sim, meas) for n in s.notices]
    if meas_mesh_frequency_hz is None and mesh_frequency_hz is not None:
        notices.append("the measured operating point is not given: the simulation's GMF is assumed for it")
    mf_m = meas_mesh_frequency_hz if meas_mesh_frequency_hz is not None else mesh_frequency_hz
    sh_m = meas_shaft_frequencies_hz if meas_shaft_frequencies_hz is not None else shaft_frequencies_hz
    fmax = min(sim.fs_hz, meas.fs_hz) / 2
    if fmax_hz is not None:
        fmax = min(fmax, check_real("fmax_hz", fmax_hz, 0.0, lo_open=True, unit="Hz"))
    if tol_hz is not None:
        tol_hz = check_real("tol_hz", tol_hz, 0.0, unit="Hz")
    gmfs = (mesh_frequency_hz, mf_m)
    by_order = None not in gmfs
    # the same highest mesh order on both sides (each below its own Nyquist frequency)
    o_max = min(sim.fs_hz / 2 / mesh_frequency_hz, meas.fs_hz / 2 / mf_m) if by_order else None
    if by_order and fmax_hz is not None:
        o_max = min(o_max, fmax_hz / mesh_frequency_hz)

    def analyse(s: MeasuredSignal, t0, gmf, shafts):
        t, x = s.steady(t0)
        spec = sig.amplitude_spectrum(x, s.fs_hz, window)
        f_top = o_max * gmf if by_order else fmax
        fit = None
        if gmf is not None:
            fit = sig.fit_gear_lines(t, x, gmf, shafts, fmax_hz=min(f_top, 0.999 * s.fs_hz / 2),
                                     n_sidebands=n_sidebands, n_shaft_harmonics=n_shaft_harmonics,
                                     window=window if window in sig.LINE_FIT_WINDOWS else "hann")
            notices.extend(f"{s.name}: {n}" for n in fit.notes)
            rest = sig.significant_peaks(fit.residual, n_peaks=3 * n_peaks, threshold_db=threshold_db,
                                         fmax_hz=f_top)
            rest = sig.label_peaks(rest, gmf, shafts, df_hz=spec.df_hz)
            free = sorted((p for p in rest if p.label is None), key=lambda p: -p.amplitude)[:n_peaks]
        else:
            free = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=f_top)
        peaks = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=f_top)
        if gmf is not None or shafts:
            peaks = sig.label_peaks(peaks, gmf, shafts, df_hz=spec.df_hz)
        scale = normalisation_factor(x, spec, normalise, mesh_frequency_hz=gmf, peaks=peaks, lines=fit)
        return spec, peaks, free, fit, scale

    s_spec, s_pk, s_free, s_fit, s_scale = analyse(sim, t_start_s, mesh_frequency_hz, shaft_frequencies_hz)
    m_spec, m_pk, m_free, m_fit, m_scale = analyse(meas, meas_t_start_s, mf_m, sh_m)

    def scaled(peaks, scale):
        return [sig.Peak(p.frequency_hz, p.amplitude / scale, p.phase_rad, p.label, p.bin) for p in peaks]
    matches: list[LineMatch] = []
    if s_fit is not None and m_fit is not None:
        st = {p.label: (p, snr, bf) for p, snr, bf in _table_peaks(s_fit)}
        mt = {p.label: (p, snr, bf) for p, snr, bf in _table_peaks(m_fit)}
        for lab in st.keys() & mt.keys():
            (p, sn_s, bf_s), (q, sn_m, bf_m) = st[lab], mt[lab]
            if bf_s and bf_m:
                continue              # noise on both sides: no line to compare
            matches.append(LineMatch(lab, p.frequency_hz, p.amplitude / s_scale, q.frequency_hz,
                                     q.amplitude / m_scale, lab, p.frequency_hz / mesh_frequency_hz,
                                     q.frequency_hz / mf_m, sn_s, sn_m, bf_s or bf_m))
    refs = dict(sim_ref_hz=mesh_frequency_hz, meas_ref_hz=mf_m) if by_order else {}
    min_tol = 2.0 * max(s_spec.df_hz, m_spec.df_hz)
    matches += match_peaks(scaled(s_free if s_fit is not None else s_pk, s_scale),
                           scaled(m_free if m_fit is not None else m_pk, m_scale), tol_hz=tol_hz,
                           min_tol_hz=min_tol, **refs)
    matches.sort(key=lambda m: (not m.matched, m.sim_frequency_hz if m.sim_frequency_hz is not None
                                else m.meas_frequency_hz))
    return SpectrumComparison(s_spec, m_spec, scaled(s_pk, s_scale), scaled(m_pk, m_scale), matches, normalise,
                              s_scale, m_scale, sim.name, meas.name, sim.unit, meas.unit, mesh_frequency_hz,
                              mf_m, s_fit, m_fit, tuple(dict.fromkeys(notices)))
