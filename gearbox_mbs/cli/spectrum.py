"""``gearbox-mbs spectrum FILE``: labelled amplitude spectrum of a results file or a measured recording."""

from __future__ import annotations

import sys

import numpy as np

from gearbox_mbs.errors import ParameterError, check_int, check_real


def add_arguments(p) -> None:
    p.add_argument("file", metavar="FILE", help="results .npz or measured .csv/.wav/.mat/.uff/.tdms")
    p.add_argument("--channel", default=None,
                   help="channel/column/variable name or index; several as NAME,NAME,… (one analysis each; "
                        "--json: a list under `channels`)")
    p.add_argument("--fs", type=float, default=None, metavar="HZ", help="sampling rate if the file has none")
    p.add_argument("--teeth", type=int, default=None, metavar="Z", help="teeth of the gear whose speed is given")
    p.add_argument("--speed-rpm", type=float, default=None, metavar="N", help="speed of that gear [rpm]")
    p.add_argument("--mate-teeth", type=int, default=None, metavar="Z2",
                   help="teeth of the mating gear (adds its shaft lines f2 = f1·Z/Z2)")
    p.add_argument("--speed-tolerance", type=float, default=2.0, metavar="PCT",
                   help="the running speed of a measured file is estimated from its gear lines within ±PCT %% "
                        "of --speed-rpm (default 2; 0 keeps the nominal speed)")
    p.add_argument("--speed-exact", action="store_true",
                   help="take --speed-rpm as the exact running speed (no estimate from the data)")
    p.add_argument("--sidebands", type=int, default=3, metavar="K",
                   help="sidebands ±1…K of every shaft around each GMF harmonic in the line table (default 3)")
    p.add_argument("--shaft-harmonics", type=int, default=6, metavar="M",
                   help="shaft harmonics 1…M in the line table (default 6)")
    p.add_argument("--label-tol", type=float, default=None, metavar="HZ",
                   help="largest distance of a line from a gear line it is labelled as (default 0.2·Δf)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="start of the steady state [s] (default: a results file's steady_start, else 0)")
    p.add_argument("--window", default="hann", help="scipy.signal window (hann, flattop, boxcar, …)")
    p.add_argument("--n-peaks", type=int, default=20, help="number of lines reported")
    p.add_argument("--threshold-db", type=float, default=50.0, help="ignore lines this far below the largest")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ", help="upper frequency of the search")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="write the spectrum figure (dB, every gear line above the noise floor marked and labelled)")
    p.add_argument("--linear", action="store_true", help="linear amplitude axis in --plot instead of dB")
    p.add_argument("--waterfall", default=None, metavar="FILE.png",
                   help="also write the short-time spectra (run-up/run-down) as a colour map; with --speed-channel "
                        "an order waterfall (slices resampled to the shaft angle, speed on the axis)")
    p.add_argument("--segment", type=float, default=None, metavar="S",
                   help="slice length of the waterfall [s] (default: 1/16 of the record; the order waterfall: "
                        "that many seconds' revolutions at the mean speed)")
    p.add_argument("--speed-channel", default=None, metavar="NAME",
                   help="speed channel of the same file [rad/s] (results: speed.<shaft>) of the --teeth shaft: "
                        "order axis of the waterfall, speed profile of --orders")
    p.add_argument("--orders", action="store_true",
                   help="order analysis (needs --teeth or a results file): resampled to the shaft angle (from "
                        "--speed-channel, --tacho-channel, --speed-range or the running speed), gear lines in orders, "
                        "time-synchronous average and FM0/FM4/NA4/M6A/M8A/SER")
    p.add_argument("--tacho-channel", default=None, metavar="NAME",
                   help="tacho pulse channel of the same file (once per revolution of the --teeth shaft, or "
                        "--pulses-per-rev) for --orders")
    p.add_argument("--pulses-per-rev", type=int, default=1, metavar="P", help="tacho pulses per revolution")
    p.add_argument("--speed-range", default=None, metavar="RPM_LO,RPM_HI",
                   help="--orders without a speed or tacho channel: the --teeth shaft ran between these speeds "
                        "(run-up/run-down); its speed profile is estimated from the --track-order line")
    p.add_argument("--track-order", type=float, default=None, metavar="O",
                   help="order of the --teeth shaft followed for --speed-range (default: its teeth, 1×GMF)")
    p.add_argument("--welch", type=float, default=None, metavar="SEGMENT_S",
                   help="also the Welch-averaged amplitude spectrum (RMS average of segments of SEGMENT_S s, "
                        "--window, overlap --welch-overlap): its lines, labelled, and the PSD (--json: `welch`)")
    p.add_argument("--welch-overlap", type=float, default=0.5, metavar="FRAC",
                   help="overlap of the Welch segments, in [0, 1) (default 0.5)")
    p.add_argument("--envelope-gmf", type=int, default=None, metavar="K",
                   help="envelope spectrum of the band K×GMF ± --envelope-width/2 (--json: `envelope`)")
    p.add_argument("--envelope-band", default=None, metavar="LO,HI",
                   help="envelope spectrum of the band LO…HI [Hz] instead (--json: `envelope`)")
    p.add_argument("--envelope-width", type=float, default=None, metavar="HZ",
                   help="width of the --envelope-gmf band (default: one GMF, halfway to the neighbouring harmonics)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def gear_frequencies(teeth, speed_rpm, mate_teeth=None) -> tuple[float | None, dict]:
    """(mesh frequency [Hz], {"f1": [Hz], "f2": [Hz]}) from CLI-style inputs, or (None, {})."""
    if teeth is None and speed_rpm is None:
        if mate_teeth is not None:
            raise ParameterError("--mate-teeth", mate_teeth, "needs --teeth Z and --speed-rpm N too")
        return None, {}
    if teeth is None or speed_rpm is None:
        raise ParameterError("--teeth/--speed-rpm", (teeth, speed_rpm), "give both --teeth Z and --speed-rpm N")
    z = check_int("--teeth", teeth, 1)
    n = check_real("--speed-rpm", speed_rpm, 0.0, lo_open=True, unit="rpm")
    f1 = n / 60.0
    shafts = {"f1": f1}
    if mate_teeth is not None:
        shafts["f2"] = f1 * z / check_int("--mate-teeth", mate_teeth, 1)
    return z * f1, shafts


def operating_point(path, teeth, speed_rpm, mate_teeth=None) -> tuple[float | None, dict, float | None, dict]:
    """(mesh frequency [Hz], shaft frequencies [Hz], speed [rpm], results hints) from the CLI gear options,
    else from a results file's metadata (:func:`gearbox_mbs.post.field_data.results_hints`)."""
    from gearbox_mbs.post.field_data import results_hints
    gmf, shafts = gear_frequencies(teeth, speed_rpm, mate_teeth)
    hints = results_hints(path)
    if gmf is None and "mesh_frequency_hz" in hints:     # a results file knows its operating point
        gmf, shafts = hints["mesh_frequency_hz"], dict(hints.get("shaft_frequencies_hz", {}))
        speed_rpm = hints.get("speed_rpm")
    return gmf, shafts, speed_rpm, hints


def running_speed(t, x, gmf, shafts, speed_rpm, *, exact: bool, tolerance_pct: float, fmax_hz=None):
    """The operating point a recording ran at: (GMF [Hz], shaft frequencies [Hz], speed [rpm], info, notices).

    Unless ``exact``, the speed is estimated from the gear lines of ``x`` (samples at ``t`` [s]) within
    ±``tolerance_pct`` [%] of the nominal one (:func:`gearbox_mbs.post.signal.estimate_speed`); ``info`` holds
    ``speed_rpm_nominal``, ``speed_rpm_std`` (1σ), ``speed_source`` ("estimated", "nominal" or "nominal: no
    gear line found") and ``speed_drift`` (second half of the record over the first, −1).
    """
    from gearbox_mbs.post import signal as sig
    info = {"speed_rpm_nominal": speed_rpm, "speed_rpm_std": None, "speed_source": "nominal", "speed_drift": None}
    if exact or tolerance_pct <= 0 or gmf is None or speed_rpm is None:
        return gmf, shafts, speed_rpm, info, []
    est = sig.estimate_speed(t, x, gmf, shafts, rel_band=tolerance_pct / 100.0, fmax_hz=fmax_hz)
    if not est.found:
        info["speed_source"] = "nominal: no gear line found"
        return gmf, shafts, speed_rpm, info, list(est.notes)
    info.update(speed_rpm_std=speed_rpm * est.ratio_std, speed_source="estimated", speed_drift=est.drift)
    return est.mesh_frequency_hz, est.shaft_frequencies_hz, speed_rpm * est.ratio, info, list(est.notes)


def line_table(t, x, gmf, shafts, *, fmax_hz=None, n_sidebands=3, n_shaft_harmonics=6, window="hann"):
    """Gear-line table of ``x``: the :class:`gearbox_mbs.post.signal.LineFit` of every expected line up to
    ``fmax_hz`` [Hz] (GMF harmonics, ±``n_sidebands`` of every shaft, ``n_shaft_harmonics``)."""
    from gearbox_mbs.post import signal as sig
    return sig.fit_gear_lines(t, x, gmf, shafts, fmax_hz=fmax_hz, n_sidebands=n_sidebands,
                              n_shaft_harmonics=n_shaft_harmonics,
                              window=window if window in sig.LINE_FIT_WINDOWS else "hann")


def analyse(path, *, channel=None, fs_hz=None, teeth=None, speed_rpm=None, mate_teeth=None, t_start_s=None,
            window="hann", n_peaks=20, threshold_db=50.0, fmax_hz=None, speed_tolerance_pct=2.0, label_tol_hz=None,
            speed_exact=False, n_sidebands=3, n_shaft_harmonics=6, orders=False, speed_channel=None,
            tacho_channel=None, pulses_per_rev=1, speed_range_rpm=None, track_order=None, welch_segment_s=None,
            welch_overlap=0.5, envelope_gmf=None, envelope_band_hz=None, envelope_width_hz=None, speed_only=False):
    """Read, cut, transform, fit the gear lines and label → (signal, spectrum, peaks, result dict, Welch
    spectrum or None, envelope (spectrum, peaks) or None); with ``speed_only`` just the running speed: the dict
    ``speed_rpm`` [rpm] with ``speed_rpm_nominal``, ``speed_rpm_std``, ``speed_source``, ``speed_drift``.

    A nominal speed from the command line is refined from the data (±``speed_tolerance_pct`` [%]) unless
    ``speed_exact``; a results file's own operating point is exact. ``speed_range_rpm`` ("LO,HI" or a pair
    [rpm]) estimates the speed profile of a run-up for ``orders`` (without a ``--speed-rpm``, its middle is the
    nominal speed, kept exact); ``welch_segment_s`` [s] adds the Welch block, ``envelope_gmf`` (K) or
    ``envelope_band_hz`` ("LO,HI" or a pair [Hz]) the envelope block.
    """
    from gearbox_mbs.post import signal as sig
    from gearbox_mbs.post.field_data import read_signal
    # the numeric options (and --window) by their option names, before any file is read (--t-start: once the
    # record is)
    _check_window(window)
    if fs_hz is not None:
        fs_hz = check_real("--fs", fs_hz, 0.0, lo_open=True, unit="Hz")
    n_peaks = check_int("--n-peaks", n_peaks, 1)
    threshold_db = check_real("--threshold-db", threshold_db, 0.0, unit="dB")
    if fmax_hz is not None:
        fmax_hz = check_real("--fmax", fmax_hz, 0.0, lo_open=True, unit="Hz")
    tol = check_real("--speed-tolerance", speed_tolerance_pct, 0.0, 50.0, unit="%")
    if label_tol_hz is not None:
        label_tol_hz = check_real("--label-tol", label_tol_hz, 0.0, lo_open=True, unit="Hz")
    n_sidebands = check_int("--sidebands", n_sidebands, 0, 20)
    n_shaft_harmonics = check_int("--shaft-harmonics", n_shaft_harmonics, 0, 100)
    speed_range_rpm = pair_option("--speed-range", speed_range_rpm, "rpm")
    range_notice = []
    if speed_range_rpm is not None and speed_rpm is None and teeth is not None:
        speed_rpm, speed_exact = 0.5 * sum(speed_range_rpm), True
        range_notice = [(f"no --speed-rpm: the middle of --speed-range, {speed_rpm:g} rpm, labels the time spectrum "
                         "(a run-up has no one speed; its lines are read in --orders)")]
    envelope_band_hz = pair_option("--envelope-band", envelope_band_hz, "Hz")
    gmf, shafts, speed_rpm, hints = operating_point(path, teeth, speed_rpm, mate_teeth)
    s = read_signal(path, channel=channel, fs_hz=fs_hz)
    if t_start_s is None:
        t_start_s = hints.get("t_steady_s", 0.0)
    else:   # not before the record (0, or its first sample if that is earlier), not after its last sample
        t_last = s.t0_s + (s.values.size - 1) / s.fs_hz
        t_start_s = check_real("--t-start", t_start_s, min(0.0, s.t0_s), t_last, unit="s")
    t, x = s.steady(t_start_s)
    from_results = teeth is None and "mesh_frequency_hz" in hints
    gmf, shafts, speed_used, speed_info, more = running_speed(t, x, gmf, shafts, speed_rpm,
                                                              exact=speed_exact or from_results,
                                                              tolerance_pct=tol, fmax_hz=fmax_hz)
    if from_results:
        speed_info["speed_source"] = "results file"
    if speed_only:
        return {"speed_rpm": speed_used, **speed_info}
    spec = sig.amplitude_spectrum(x, s.fs_hz, window)
    notices = list(s.notices) + range_notice
    notices += more
    warnings = []
    if hints.get("status", "ok") != "ok":
        warnings.append(f"the run in {path} is {hints['status']!r}, not 'ok' ({hints.get('status_message') or 'no message'}):"
                        " its lines describe what was computed, not the steady state")
    if shafts and spec.df_hz > 0.5 * min(shafts.values()):
        warnings.append(f"frequency resolution {spec.df_hz:.3g} Hz is too coarse for the shaft lines "
                        f"({min(shafts.values()):.3g} Hz): only k×GMF is labelled; use a longer steady window")
        shafts_lab = {}
    else:
        shafts_lab = shafts
    peaks = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax_hz)
    lines, unlabelled = [], []
    if gmf is not None:
        peaks = sig.label_peaks(peaks, gmf, shafts_lab, df_hz=spec.df_hz, tol_hz=label_tol_hz)
        fit = line_table(t, x, gmf, shafts_lab, fmax_hz=fmax_hz, n_sidebands=n_sidebands,
                         n_shaft_harmonics=n_shaft_harmonics, window=window)
        notices += list(fit.notes)
        lines = fit.rows()
        # what the gear lines do not explain: the largest peaks of the residual spectrum
        rest = sig.label_peaks(sig.significant_peaks(fit.residual, n_peaks=3 * n_peaks, threshold_db=threshold_db,
                                                     fmax_hz=fmax_hz), gmf, shafts_lab, df_hz=spec.df_hz,
                               tol_hz=label_tol_hz)
        unlabelled = sorted((p for p in rest if p.label is None), key=lambda p: -p.amplitude)[:n_peaks]

    def row(p):
        r = {"frequency_hz": p.frequency_hz, "amplitude": p.amplitude, "label": p.label}
        if "f1" in shafts:
            r["order"] = p.frequency_hz / shafts["f1"]
        return r
    for r in lines:
        if "f1" in shafts:
            r["order"] = r["frequency_hz"] / shafts["f1"]
    # a measured record whose running speed was estimated: its profile is followed within the tolerance band
    running_range = None
    if speed_info["speed_source"] == "estimated" and speed_channel is None and tacho_channel is None:
        running_range = (speed_used * (1 - tol / 100.0), speed_used * (1 + tol / 100.0))
    if orders:
        out_orders = order_analysis(path, s, x, fs_hz, gmf, shafts, speed_channel=speed_channel,
                                    tacho_channel=tacho_channel, pulses_per_rev=pulses_per_rev,
                                    n_sidebands=n_sidebands, n_shaft_harmonics=n_shaft_harmonics,
                                    speed_range_rpm=speed_range_rpm, track_order=track_order,
                                    running_range_rpm=running_range)
        notices += out_orders.pop("notices")
    order_spec = out_orders.pop("_spectrum") if orders else None
    welch_spec = None
    if welch_segment_s is not None:
        out_welch, welch_spec = welch_block(x, s.fs_hz, welch_segment_s, welch_overlap, window, gmf, shafts,
                                            n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax_hz,
                                            label_tol_hz=label_tol_hz)
        warnings += out_welch.pop("warnings")
    envelope = None
    if envelope_gmf is not None or envelope_band_hz is not None:
        out_env, *envelope = envelope_block(t, x, s.fs_hz, gmf, shafts_lab, harmonic=envelope_gmf,
                                            band_hz=envelope_band_hz,
                                 width_hz=envelope_width_hz, window=window, n_peaks=n_peaks,
                                 threshold_db=threshold_db, n_shaft_harmonics=n_shaft_harmonics,
                                 label_tol_hz=label_tol_hz)
        notices += out_env.pop("notices")
    out = {"file": str(path), "channel": s.name, "unit": s.unit, "fs_hz": s.fs_hz, "n_samples": int(x.size),
           "t_start_s": float(t_start_s), "window_s": x.size / s.fs_hz, "df_hz": spec.df_hz, "window": window,
           "mesh_frequency_hz": gmf, "shaft_frequencies_hz": shafts, "speed_rpm": speed_used, **speed_info,
           "shaft_names": hints.get("shaft_names", {}) if teeth is None else {},
           "peaks": [row(p) for p in peaks], "lines": lines, "unlabelled_peaks": [row(p) for p in unlabelled],
           "warnings": warnings, "notices": notices, "status": hints.get("status")}
    if orders:
        out["orders"] = out_orders
    if welch_segment_s is not None:
        out["welch"] = out_welch
    if envelope_gmf is not None or envelope_band_hz is not None:
        out["envelope"] = out_env
    return s, spec, peaks, out, welch_spec, envelope, order_spec


def joint_speed(outs) -> dict | None:
    """The running speed of several channels of one recording from their own estimates: inverse-variance
    weighted mean [rpm] and its 1σ, with χ² per degree of freedom of the channels about it (≫ 1: they disagree
    beyond their stated uncertainties — a notice). Assumes independent errors (different sensors, their own
    noise). None unless every channel estimated its speed with a stated uncertainty."""
    if not all(o["speed_source"] == "estimated" and o["speed_rpm_std"] for o in outs):
        return None
    s = np.array([o["speed_rpm"] for o in outs])
    w = 1.0 / np.array([o["speed_rpm_std"] for o in outs]) ** 2
    mean = float(np.sum(w * s) / np.sum(w))
    chi2 = float(np.sum(w * (s - mean) ** 2) / (s.size - 1))
    notices = []
    if chi2 > 9.0:
        own = ", ".join(f"{v:.7g}" for v in s)
        notices.append(f"the channels' own speed estimates disagree beyond their uncertainties (χ²/dof = {chi2:.3g}; "
                       f"{own} rpm): the joint speed {mean:.7g} rpm is their weighted mean")
    return {"speed_rpm": mean, "speed_rpm_std": float(np.sum(w) ** -0.5), "chi2_per_dof": chi2, "notices": notices}


def pair_option(option, value, unit) -> tuple[float, float] | None:
    """``"LO,HI"`` (or a pair) → (LO, HI) with 0 < LO < HI, else a ParameterError naming ``option``."""
    if value is None:
        return None
    valid = f"must be two numbers LO,HI with 0 < LO < HI [{unit}]"
    try:
        parts = [float(v) for v in (value.split(",") if isinstance(value, str) else value)]
    except (TypeError, ValueError):
        raise ParameterError(option, value, valid) from None
    if len(parts) != 2 or not all(np.isfinite(parts)) or not 0 < parts[0] < parts[1]:
        raise ParameterError(option, value, valid)
    return parts[0], parts[1]


def _row(p, shafts) -> dict:
    r = {"frequency_hz": p.frequency_hz, "amplitude": p.amplitude, "label": p.label}
    if "f1" in shafts:
        r["order"] = p.frequency_hz / shafts["f1"]
    return r


def welch_block(x, fs_hz, segment_s, overlap, window, gmf, shafts, *, n_peaks=20, threshold_db=50.0, fmax_hz=None,
                label_tol_hz=None) -> tuple[dict, object]:
    """The ``welch`` block of ``spectrum --welch SEGMENT_S``: the Welch-averaged amplitude spectrum of ``x``
    (:func:`gearbox_mbs.post.signal.welch_amplitude_spectrum`, segments of ``segment_s`` [s] overlapping by
    ``overlap``), its largest lines labelled, and the PSD [unit²/Hz] → (dict, the averaged Spectrum)."""
    from gearbox_mbs.post import signal as sig
    seg = check_real("--welch", segment_s, 8 / fs_hz, x.size / fs_hz, unit="s (8 samples … the steady window)")
    ov = check_real("--welch-overlap", overlap, 0.0, 1.0, hi_open=True)
    spec, n_seg = sig.welch_amplitude_spectrum(x, fs_hz, segment_s=seg, window=window, overlap=ov)
    f, psd = sig.welch_psd(x, fs_hz, nperseg=spec.n_samples, window=window, overlap=ov)
    warnings = []
    shafts_lab = shafts
    if shafts and spec.df_hz > 0.5 * min(shafts.values()):
        warnings.append(f"Welch resolution {spec.df_hz:.3g} Hz is too coarse for the shaft lines "
                        f"({min(shafts.values()):.3g} Hz): only k×GMF is labelled in `welch`; use longer segments")
        shafts_lab = {}
    peaks = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax_hz)
    if gmf is not None:
        peaks = sig.label_peaks(peaks, gmf, shafts_lab, df_hz=spec.df_hz, tol_hz=label_tol_hz)
    rows = []
    for p in peaks:
        r = _row(p, shafts)
        r["psd"] = float(psd[p.bin])
        rows.append(r)
    w = spec._w
    band = (f > 0) & (f <= (fmax_hz if fmax_hz is not None else f[-1]))
    return {"segment_s": spec.n_samples / fs_hz, "n_per_segment": spec.n_samples, "overlap": ov,
            "n_segments": n_seg, "window": window, "df_hz": spec.df_hz,
            "enbw_hz": float(fs_hz * np.sum(w ** 2) / np.sum(w) ** 2), "psd_median": float(np.median(psd[band])),
            "peaks": rows, "warnings": warnings}, spec


def envelope_block(t, x, fs_hz, gmf, shafts, *, harmonic=None, band_hz=None, width_hz=None, window="hann",
                   n_peaks=20, threshold_db=50.0, n_shaft_harmonics=6, label_tol_hz=None):
    """``(block, spectrum, peaks)``: the ``envelope`` block — the envelope spectrum of the band
    ``harmonic``×GMF ± ``width_hz``/2 (default
    width one GMF) or of ``band_hz`` = (LO, HI) [Hz] (:func:`gearbox_mbs.post.signal.envelope_signal`), its
    lines standing above its noise labelled as shaft harmonics, and the least-squares line table of the shaft harmonics
    1…``n_shaft_harmonics`` below half the band width (the modulations the band holds)."""
    from gearbox_mbs.post import signal as sig
    nyq = fs_hz / 2
    if harmonic is not None:
        if gmf is None:
            raise ParameterError("--envelope-gmf", harmonic, "needs the gear (--teeth Z --speed-rpm N, or a results "
                                                             "file); or give --envelope-band LO,HI")
        k = check_int("--envelope-gmf", harmonic, 1)
        bw = gmf if width_hz is None else check_real("--envelope-width", width_hz, 0.0, lo_open=True, unit="Hz")
        lo, hi = k * gmf - bw / 2, k * gmf + bw / 2
        if lo <= 0 or hi >= nyq:
            raise ParameterError("--envelope-gmf", k, f"the band {lo:.6g} … {hi:.6g} Hz must lie in (0, {nyq:g}) Hz "
                                                      "(below Nyquist): a lower K or a narrower --envelope-width")
    else:
        lo, hi = band_hz
        if hi >= nyq:
            raise ParameterError("--envelope-band", f"{lo:g},{hi:g}", f"must lie below Nyquist, {nyq:g} Hz")
        k = None
    centre, bw = 0.5 * (lo + hi), hi - lo
    env = sig.envelope_signal(x, fs_hz, centre, bw)
    spec = sig.amplitude_spectrum(env, fs_hz, window)
    top = 0.5 * bw
    # the lines standing above the local noise by more than noise alone reaches (1 % false alarms per spectrum),
    # and above round-off (1e-10 of the signal's peak: an empty band has an envelope of round-off only)
    peaks = sig.label_peaks(sig.significant_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=top,
                                                  min_amplitude=1e-10 * float(np.max(np.abs(x)))),
                            None, shafts, df_hz=spec.df_hz, tol_hz=label_tol_hz, n_shaft_harmonics=n_shaft_harmonics)
    lines, notes = [], []
    if shafts and n_shaft_harmonics and min(shafts.values()) < min(top, 0.999 * nyq):
        fit = sig.fit_gear_lines(t, env, None, shafts, fmax_hz=top, n_shaft_harmonics=n_shaft_harmonics,
                                 window=window if window in sig.LINE_FIT_WINDOWS else "hann")
        lines, notes = fit.rows(), [f"envelope: {n}" for n in fit.notes]
        for r in lines:
            if "f1" in shafts:
                r["order"] = r["frequency_hz"] / shafts["f1"]
    return {"band_hz": [lo, hi], "centre_hz": centre, "bandwidth_hz": bw, "gmf_harmonic": k, "window": window,
            "df_hz": spec.df_hz, "envelope_mean": float(np.mean(env)), "peaks": [_row(p, shafts) for p in peaks],
            "lines": lines, "notices": notes}, spec, peaks


def order_analysis(path, s, x, fs_arg, gmf, shafts, *, speed_channel=None, tacho_channel=None, pulses_per_rev=1,
                   n_sidebands=3, n_shaft_harmonics=6, speed_range_rpm=None, track_order=None,
                   running_range_rpm=None) -> dict:
    """The ``orders`` block of ``spectrum --orders``: the steady window ``x`` of signal ``s`` resampled to the
    angle of shaft f1 (speed profile from a speed channel [rad/s], a tacho channel, estimated from the
    ``track_order`` line within ``speed_range_rpm`` = (LO, HI) [rpm] for a run-up without either, or within
    ``running_range_rpm`` around an estimated running speed — a drift within the record smears the orders of a
    constant-speed resampling — else the constant f1), its gear lines fitted in orders, the time-synchronous
    average and the condition indicators of that shaft."""
    from gearbox_mbs.post import signal as sig
    from gearbox_mbs.post.field_data import read_signal
    if gmf is None or "f1" not in shafts:
        raise ParameterError("--orders", True, "needs the gear (--teeth Z --speed-rpm N, or a results file)")
    if speed_channel is not None and tacho_channel is not None:
        raise ParameterError("--tacho-channel", tacho_channel, "give either --speed-channel or --tacho-channel")
    if speed_range_rpm is not None and (speed_channel is not None or tacho_channel is not None):
        raise ParameterError("--speed-range", f"{speed_range_rpm[0]:g},{speed_range_rpm[1]:g}",
                             "estimates the speed without a channel: give either it or --speed-channel/--tacho-channel")
    teeth = int(round(gmf / shafts["f1"]))
    extra, notices = {}, []
    n0 = s.values.size - x.size

    def steady_part(name, option):
        other = read_signal(path, channel=name, fs_hz=fs_arg)
        if other.values.size != s.values.size or other.fs_hz != s.fs_hz:
            raise ParameterError(option, name, f"must be sampled like {s.name!r} ({s.values.size} samples)")
        return other.values[n0:]
    if speed_channel is not None:
        speed, source = np.abs(steady_part(speed_channel, "--speed-channel")) / (2 * np.pi), f"channel {speed_channel}"
    elif tacho_channel is not None:
        speed = sig.speed_from_tacho(steady_part(tacho_channel, "--tacho-channel"), s.fs_hz,
                                     pulses_per_rev=check_int("--pulses-per-rev", pulses_per_rev, 1))
        source = f"tacho {tacho_channel}"
    elif speed_range_rpm is not None or running_range_rpm is not None:
        given = speed_range_rpm is not None
        order = float(teeth) if track_order is None else check_real("--track-order", track_order, 0.0, lo_open=True)
        lo, hi = (speed_range_rpm if given else running_range_rpm)
        lo, hi = lo / 60.0, hi / 60.0
        if order * hi >= 0.5 * s.fs_hz and given:
            raise ParameterError("--speed-range", f"{speed_range_rpm[0]:g},{speed_range_rpm[1]:g}",
                                 f"puts order {order:g} at {order * hi:.6g} Hz, above Nyquist ({s.fs_hz / 2:g} Hz): "
                                 "a lower --track-order")
        prof = None
        if order * hi < 0.5 * s.fs_hz:
            # the nearest other line: a sideband of f1 (1 order) or of another shaft (its order)
            sep = min([1.0, *(v / shafts["f1"] for k, v in shafts.items() if k != "f1")])
            prof = sig.estimate_speed_profile(x, s.fs_hz, order, (lo, hi), separation_orders=sep)
        if prof is not None and (given or (prof.line_snr_db >= sig.FLOOR_MARGIN_DB and not prof.notes)):
            speed = prof.speed_hz
            source = f"estimated from the order-{order:g} line (no tacho)" if given else \
                f"estimated from the order-{order:g} line within ±{100 * (hi - lo) / (hi + lo):.3g} % of the running speed"
            extra = {"speed_rpm_min": 60 * float(np.min(speed)), "speed_rpm_max": 60 * float(np.max(speed)),
                     "speed_rpm_start": 60 * float(speed[0]), "speed_rpm_end": 60 * float(speed[-1]),
                     "tracked_order": order, "tracked_line_snr_db": prof.line_snr_db}
            notices += list(prof.notes)
        else:
            speed, source = shafts["f1"], "running speed (constant)"
            why = "; ".join(prof.notes) if prof is not None and prof.notes else \
                f"the order-{order:g} line is too weak in short slices"
            notices.append(f"the speed profile is not followed ({why}): the constant running speed resamples the record")
    else:
        speed, source = shafts["f1"], "running speed (constant)"
    ang, xa, spr = sig.angular_resample(x, s.fs_hz, speed)
    order_shafts = {k: v / shafts["f1"] for k, v in shafts.items()}
    fit = sig.fit_gear_lines(ang, xa, float(teeth), order_shafts, n_sidebands=n_sidebands,
                             n_shaft_harmonics=n_shaft_harmonics, fmax_hz=min(0.45 * spr, 6.5 * teeth))
    rows = []
    for r in fit.rows():
        r["order"] = r.pop("frequency_hz")
        rows.append(r)
    tsa, n_rev = sig.time_synchronous_average(xa, spr)
    ci = sig.condition_indicators(tsa, teeth)
    return {"_spectrum": sig.order_spectrum(xa, spr), "speed_profile": source, **extra, "samples_per_rev": spr,
            "n_revolutions": n_rev, "teeth": teeth, "lines": rows, "tsa_rms": float(np.sqrt(np.mean((tsa - tsa.mean()) ** 2))), "fm0": ci.fm0,
            "fm4": ci.fm4, "na4": ci.na4, "m6a": ci.m6a, "m8a": ci.m8a, "ser": ci.ser, "notices": notices + list(fit.notes)}


def _check_window(window) -> None:
    """``--window``: a scipy.signal window that needs no parameter, else a ParameterError naming the option."""
    import scipy.signal
    try:
        scipy.signal.get_window(window, 8, fftbins=True)
    except (ValueError, TypeError) as err:
        raise ParameterError("--window", window, "must be a scipy.signal window name that needs no parameter, "
                             f"e.g. hann, flattop, boxcar, hamming, blackmanharris (scipy: {err})") from None


def channel_list(path, channel) -> list:
    """``--channel``: one name/index, or several as ``NAME,NAME,…`` (a name that itself holds a comma is taken
    whole) → list of channel selectors (``[None]`` for the file's default)."""
    if channel is None or "," not in str(channel):
        return [channel]
    from gearbox_mbs.post.field_data import channel_names
    names = channel_names(path)
    if str(channel).lower() in {n.lower() for n in names}:
        return [channel]
    parts = [c.strip() for c in str(channel).split(",")]
    if any(not c for c in parts) or len(set(parts)) != len(parts):
        raise ParameterError("--channel", channel, "a list of channels is NAME,NAME,… with no empty or repeated name")
    return parts


def _check_options(args) -> None:
    """Options that only set another one, or exclude each other: one line naming the option, before any work."""
    if args.segment is not None and not args.waterfall:      # would be ignored silently
        raise ParameterError("--segment", args.segment, "only sets the waterfall: give --waterfall FILE.png too")
    if args.speed_channel is not None and not (args.waterfall or args.orders):
        raise ParameterError("--speed-channel", args.speed_channel,
                             "only sets the waterfall or the order analysis: give --waterfall FILE.png or --orders")
    for option, value in (("--tacho-channel", args.tacho_channel), ("--pulses-per-rev", args.pulses_per_rev),
                          ("--speed-range", args.speed_range)):
        if value not in (None, 1) and not args.orders:
            raise ParameterError(option, value, "only sets the order analysis: give --orders too")
    if args.track_order is not None and args.speed_range is None:
        raise ParameterError("--track-order", args.track_order, "only sets --speed-range: give --speed-range "
                                                                "RPM_LO,RPM_HI too")
    if args.welch_overlap != 0.5 and args.welch is None:
        raise ParameterError("--welch-overlap", args.welch_overlap, "only sets --welch: give --welch SEGMENT_S too")
    if args.envelope_gmf is not None and args.envelope_band is not None:
        raise ParameterError("--envelope-band", args.envelope_band, "give either --envelope-gmf K or --envelope-band LO,HI")
    if args.envelope_width is not None and args.envelope_gmf is None:
        raise ParameterError("--envelope-width", args.envelope_width, "only sets --envelope-gmf: give --envelope-gmf K too")


def run(args) -> int:
    from gearbox_mbs.io import check_output_paths
    check_output_paths(**{"--plot": args.plot, "--waterfall": args.waterfall})
    _check_options(args)
    channels = channel_list(args.file, args.channel)
    if len(channels) > 1 and args.waterfall:
        raise ParameterError("--waterfall", args.waterfall, f"takes one channel ({len(channels)} given in --channel)")
    def analyse_all(speed_rpm, speed_exact, speed_only=False):
        return [analyse(args.file, channel=c, fs_hz=args.fs, teeth=args.teeth, speed_rpm=speed_rpm,
                        mate_teeth=args.mate_teeth, t_start_s=args.t_start, window=args.window, n_peaks=args.n_peaks,
                        threshold_db=args.threshold_db, fmax_hz=args.fmax, speed_tolerance_pct=args.speed_tolerance,
                        label_tol_hz=args.label_tol, speed_exact=speed_exact, n_sidebands=args.sidebands,
                        n_shaft_harmonics=args.shaft_harmonics, orders=args.orders, speed_channel=args.speed_channel,
                        tacho_channel=args.tacho_channel, pulses_per_rev=args.pulses_per_rev,
                        speed_range_rpm=args.speed_range, track_order=args.track_order, welch_segment_s=args.welch,
                        welch_overlap=args.welch_overlap, envelope_gmf=args.envelope_gmf,
                        envelope_band_hz=args.envelope_band, envelope_width_hz=args.envelope_width,
                        speed_only=speed_only)
                for c in channels]
    # several channels: each one's own running speed first, then every table at their joint speed
    own = analyse_all(args.speed_rpm, args.speed_exact, speed_only=True) if len(channels) > 1 else []
    joint = joint_speed(own) if own else None
    results = analyse_all(args.speed_rpm, args.speed_exact) if joint is None else analyse_all(joint["speed_rpm"], True)
    if joint is not None:
        for r, o in zip(results, own):
            r[3].update(speed_rpm_nominal=o["speed_rpm_nominal"], speed_rpm_std=joint["speed_rpm_std"],
                        speed_source=f"joint estimate over {len(own)} channels", speed_drift=o["speed_drift"],
                        speed_rpm_channel=o["speed_rpm"], speed_rpm_channel_std=o["speed_rpm_std"])
            r[3]["notices"] += joint["notices"]
    # the waterfall's options (--segment, --speed-channel) are checked before any figure is written
    waterfall = _waterfall_figure(args, results[0][0], results[0][3]) if args.waterfall else None
    if args.plot:
        _write_plot(args, results)
        for r in results:
            r[3]["plot"] = str(args.plot)
    if waterfall is not None:
        import matplotlib.pyplot as plt
        from gearbox_mbs.io import save_figure_atomic
        save_figure_atomic(waterfall, args.waterfall)
        plt.close(waterfall)
        results[0][3]["waterfall"] = str(args.waterfall)
    if args.json:
        from gearbox_mbs.cli import emit_json
        if len(results) == 1:
            emit_json(results[0][3])
        else:
            top = {"file": str(args.file), "channel_names": [r[3]["channel"] for r in results],
                   "channels": [r[3] for r in results]}
            if joint is not None:
                top["speed"] = {k: joint[k] for k in ("speed_rpm", "speed_rpm_std", "chi2_per_dof")}
            if args.plot:
                top["plot"] = str(args.plot)
            emit_json(top)
        return 0
    for i, (s, spec, peaks, out, *_) in enumerate(results):
        if i:
            print()
        _print_text(args, s, spec, peaks, out)
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _write_plot(args, results) -> None:
    """The spectrum figure: one row per channel — the spectrum, the Welch average (--welch) drawn over it; with
    --envelope-gmf/--envelope-band the envelope spectrum beside it; with --orders the order spectrum (the record
    resampled to the pinion shaft's angle), every gear line above the noise marked and labelled."""
    from gearbox_mbs.io import save_figure_atomic
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from gearbox_mbs.post import signal as sig
    has_env, has_orders = results[0][5] is not None, results[0][6] is not None
    ratios = [10] + [6] * has_env + [8] * has_orders
    fig, axes = plt.subplots(len(results), len(ratios), figsize=(sum(ratios), 4.8 * len(results)), squeeze=False,
                             gridspec_kw={"width_ratios": ratios})
    for row, (s, spec, peaks, out, welch_spec, envelope, order_spec) in enumerate(results):
        ax = axes[row, 0]
        marks = [(r["frequency_hz"], r["label"]) for r in out["lines"] if not r["below_floor"]]
        sig.spectrum_figure(spec, peaks, unit=s.unit, title=f"{s.name} ({args.file})", fmax_hz=args.fmax,
                            db=not args.linear, lines=marks, ax=ax, label="spectrum" if welch_spec is not None else None)
        if welch_spec is not None:
            a = welch_spec.amplitude
            ax.plot(welch_spec.frequency_hz, 20 * np.log10(np.maximum(a, 1e-300)) if not args.linear else a, lw=0.9,
                    label=f"Welch average, {out['welch']['n_segments']} × {out['welch']['segment_s']:.3g} s "
                          f"({100 * out['welch']['overlap']:g} % overlap)")
            ax.legend(loc="upper right", fontsize=8)
        if envelope is not None:
            e = out["envelope"]
            env_spec, env_peaks = envelope
            band = f"{e['band_hz'][0]:.5g} … {e['band_hz'][1]:.5g} Hz" + (
                f" ({e['gmf_harmonic']}×GMF)" if e["gmf_harmonic"] else "")
            marks = [(r["frequency_hz"], r["label"]) for r in e["lines"] if not r["below_floor"]]
            ax_e = axes[row, 1]
            sig.spectrum_figure(env_spec, env_peaks, unit=s.unit, title=f"{s.name}: envelope spectrum of {band}",
                                fmax_hz=0.5 * e["bandwidth_hz"], db=not args.linear, lines=marks, ax=ax_e)
        if order_spec is not None:
            o = out["orders"]
            ax_o = axes[row, -1]
            marks = [(r["order"], r["label"]) for r in o["lines"] if not r["below_floor"]]
            top = max([m[0] for m in marks], default=2.0 * o["teeth"])
            sig.spectrum_figure(order_spec, (), unit=s.unit, title=f"{s.name}: order spectrum ({o['speed_profile']})",
                                fmax_hz=min(order_spec.frequency_hz[-1], 1.1 * top), db=not args.linear, lines=marks,
                                ax=ax_o)
            ax_o.set_xlabel("order [per revolution of the pinion shaft]")
    fig.tight_layout()
    save_figure_atomic(fig, args.plot)
    plt.close(fig)


def _print_text(args, s, spec, peaks, out) -> None:
    """The human-readable tables of one channel."""
    unit = f" [{s.unit}]" if s.unit else ""
    print(f"{out['file']}: channel {s.name!r}, fs = {s.fs_hz:g} Hz, window {out['window_s']:.4g} s "
          f"(Δf = {spec.df_hz:.4g} Hz, {args.window})")
    if out["mesh_frequency_hz"] is not None:
        rpm = ""
        if out["speed_rpm"]:
            rpm = f" ({out['speed_rpm']:.7g} rpm, {out['speed_source']}"
            if out["speed_rpm_std"] is not None:
                rpm += f" ± {out['speed_rpm_std']:.2g} rpm from nominal {out['speed_rpm_nominal']:.7g}"
            rpm += ")"
        names = out["shaft_names"]
        sh = ", ".join(f"{k} = {v:.6g} Hz" + (f" ({names[k]})" if k in names else "")
                       for k, v in out["shaft_frequencies_hz"].items())
        print(f"GMF = {out['mesh_frequency_hz']:.7g} Hz{rpm}, {sh}")
    for w in out["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    for w in out["notices"]:
        print(f"notice: {w}", file=sys.stderr)
    print(f"{'frequency [Hz]':>15} {'amplitude' + unit:>18}  label")
    for p in peaks:
        print(f"{p.frequency_hz:15.4f} {p.amplitude:18.6g}  {p.label or '-'}")
    if out["lines"]:
        _print_line_table("gear lines", out["lines"], "frequency_hz", "frequency [Hz]", unit, always=True)
    if out["unlabelled_peaks"]:
        print("largest lines the gear lines do not explain:")
        for r in out["unlabelled_peaks"]:
            print(f"{'-':>16} {r['frequency_hz']:15.4f} {r['amplitude']:18.6g}")
    if "welch" in out:
        w = out["welch"]
        print(f"Welch average: {w['n_segments']} segments of {w['segment_s']:.4g} s, {100 * w['overlap']:g} % overlap "
              f"(Δf = {w['df_hz']:.4g} Hz, median PSD {w['psd_median']:.3g} {'(' + s.unit + ')²' if s.unit else ''}/Hz):")
        for r in w["peaks"]:
            print(f"{r['frequency_hz']:15.4f} {r['amplitude']:18.6g}  {r['label'] or '-'}")
    if "envelope" in out:
        e = out["envelope"]
        band = f"{e['band_hz'][0]:.6g} … {e['band_hz'][1]:.6g} Hz"
        print(f"envelope spectrum of {band}" + (f" ({e['gmf_harmonic']}×GMF)" if e["gmf_harmonic"] else "") + ":")
        for r in e["peaks"]:
            print(f"{r['frequency_hz']:15.4f} {r['amplitude']:18.6g}  {r['label'] or '-'}")
    if "orders" in out:
        o = out["orders"]
        print(f"orders ({o['speed_profile']}, {o['n_revolutions']} revolutions): FM0 {o['fm0']:.4g}, FM4 {o['fm4']:.4g}, "
              f"NA4 {o['na4']:.4g}, M6A {o['m6a']:.4g}, M8A {o['m8a']:.4g}, SER {o['ser']:.4g}")
        if "speed_rpm_start" in o:
            print(f"speed profile: {o['speed_rpm_start']:.6g} rpm at the start, {o['speed_rpm_end']:.6g} rpm at the end "
                  f"({o['speed_rpm_min']:.6g} … {o['speed_rpm_max']:.6g} rpm)")
        _print_line_table("gear lines in orders", o["lines"], "order", "order", unit)


def _print_line_table(title: str, rows, key: str, column: str, unit: str, always: bool = False) -> None:
    """A least-squares gear-line table (rows of :meth:`~gearbox_mbs.post.signal.LineFit.rows`, their position
    under ``key``): the lines above the noise floor; the heading alone when none is (only with ``always``)."""
    from gearbox_mbs.post import signal as sig
    shown = [r for r in rows if not r["below_floor"]]
    if not shown and not always:
        return
    print(f"{title} (least-squares fit; {len(rows) - len(shown)} more within {sig.FLOOR_MARGIN_DB:g} dB of the "
          "noise floor not shown)" + (":" if shown else ""))
    if shown:
        print(f"{'label':>16} {column:>15} {'amplitude' + unit:>18} {'SNR [dB]':>9}")
    for r in shown:
        flag = "" if r["resolved"] else "  (not resolved from a neighbour)"
        print(f"{r['label']:>16} {r[key]:15.4f} {r['amplitude']:18.6g} {r['snr_db']:9.1f}{flag}")


def _waterfall_figure(args, s, out):
    """The waterfall of the whole record (not only the steady part) as a figure: short-time spectra over time;
    with ``--speed-channel`` an order waterfall instead (slices resampled to the shaft angle,
    :mod:`gearbox_mbs.post.order_tracking`: every order stays one line through a run-up), speed on the axis, the
    GMF orders marked; its slices of ``--segment`` s at the mean speed, in whole revolutions' worth."""
    import math

    import matplotlib
    matplotlib.use("Agg")

    from gearbox_mbs.post import signal as sig
    from gearbox_mbs.post.field_data import read_signal
    seg = args.segment if args.segment is not None else s.duration_s / 16
    seg = check_real("--segment", seg, 0.0, s.duration_s, lo_open=True, unit="s")
    if not args.speed_channel:
        wf = sig.waterfall(s.values, s.fs_hz, segment_s=seg, t0_s=s.t0_s)
        fig = wf.figure(fmax_hz=args.fmax)
        fig.axes[0].set_title(f"{s.name}: short-time spectra ({seg:.3g} s slices)")
        return fig
    from gearbox_mbs.post.order_tracking import order_waterfall_arrays, waterfall_figure
    sp = read_signal(args.file, channel=args.speed_channel, fs_hz=args.fs)
    if sp.values.size != s.values.size:
        raise ParameterError("--speed-channel", args.speed_channel,
                             f"must be sampled like {s.name!r} ({s.values.size} samples)")
    speed = np.asarray(sp.values, float)      # [rad/s] (results contract: speed.<shaft>)
    if not np.all(np.abs(speed) > 0):
        raise ParameterError("--speed-channel", args.speed_channel, "must be non-zero throughout the record (an "
                             "order waterfall needs the shaft turning)")
    f_mean = float(np.mean(np.abs(speed))) / (2 * math.pi)
    t = s.t0_s + np.arange(s.values.size) / s.fs_hz
    wf = order_waterfall_arrays(t, s.values, speed, revs_per_slice=seg * f_mean, channel=s.name,
                                shaft=args.speed_channel.removeprefix("speed."), unit=s.unit,
                                gmf_order=_gmf_order(out, args.speed_channel))
    return waterfall_figure(wf, order_max=args.fmax / f_mean if args.fmax else None)


def _gmf_order(out, speed_channel) -> float | None:
    """Mesh order of the shaft of ``speed_channel`` [-]: a results file's ``speed.<shaft>`` through its shaft
    names, a measured file's through --teeth (the speed channel is that shaft's); None when unknown."""
    gmf = out.get("mesh_frequency_hz")
    shafts, names = out.get("shaft_frequencies_hz") or {}, out.get("shaft_names") or {}
    shaft = speed_channel.removeprefix("speed.")
    label = next((k for k, v in names.items() if v == shaft), None) if names else "f1"
    f = shafts.get(label) if label else None
    return gmf / f if gmf and f else None