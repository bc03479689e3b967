"""``gearbox-mbs spectrum FILE``: labelled amplitude spectrum of a results file or a measured recording."""

from __future__ import annotations

import sys

import numpy as np

from gearbox_mbs.errors import ParameterError, check_int, check_real


def add_arguments(p) -> None:
    p.add_argument("file", metavar="FILE", help="results .npz or measured .csv/.wav/.mat/.uff/.tdms")
    p.add_argument("--channel", default=None, help="channel/column/variable name or index")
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
                   help="also write the short-time spectra (run-up/run-down) as a colour map")
    p.add_argument("--segment", type=float, default=None, metavar="S",
                   help="slice length of the waterfall [s] (default: 1/16 of the record)")
    p.add_argument("--speed-channel", default=None, metavar="NAME",
                   help="speed channel of the same file [rad/s] (results: speed.<shaft>) of the --teeth shaft: "
                        "order axis of the waterfall, speed profile of --orders")
    p.add_argument("--orders", action="store_true",
                   help="order analysis (needs --teeth or a results file): resampled to the shaft angle (from "
                        "--speed-channel, --tacho-channel or the running speed), gear lines in orders, "
                        "time-synchronous average and FM0/FM4/NA4/M6A/M8A/SER")
    p.add_argument("--tacho-channel", default=None, metavar="NAME",
                   help="tacho pulse channel of the same file (once per revolution of the --teeth shaft, or "
                        "--pulses-per-rev) for --orders")
    p.add_argument("--pulses-per-rev", type=int, default=1, metavar="P", help="tacho pulses per revolution")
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
            tacho_channel=None, pulses_per_rev=1):
    """Read, cut, transform, fit the gear lines and label → (signal, spectrum, peaks, result dict).

    A nominal speed from the command line is refined from the data (±``speed_tolerance_pct`` [%]) unless
    ``speed_exact``; a results file's own operating point is exact.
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
    gmf, shafts, speed_rpm, hints = operating_point(path, teeth, speed_rpm, mate_teeth)
    s = read_signal(path, channel=channel, fs_hz=fs_hz)
    if t_start_s is None:
        t_start_s = hints.get("t_steady_s", 0.0)
    else:   # not before the record (0, or its first sample if that is earlier), not after its last sample
        t_last = s.t0_s + (s.values.size - 1) / s.fs_hz
        t_start_s = check_real("--t-start", t_start_s, min(0.0, s.t0_s), t_last, unit="s")
    t, x = s.steady(t_start_s)
    spec = sig.amplitude_spectrum(x, s.fs_hz, window)
    notices = list(s.notices)
    from_results = teeth is None and "mesh_frequency_hz" in hints
    gmf, shafts, speed_used, speed_info, more = running_speed(t, x, gmf, shafts, speed_rpm,
                                                              exact=speed_exact or from_results,
                                                              tolerance_pct=tol, fmax_hz=fmax_hz)
    if from_results:
        speed_info["speed_source"] = "results file"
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
    if orders:
        out_orders = order_analysis(path, s, x, fs_hz, gmf, shafts, speed_channel=speed_channel,
                                    tacho_channel=tacho_channel, pulses_per_rev=pulses_per_rev,
                                    n_sidebands=n_sidebands, n_shaft_harmonics=n_shaft_harmonics)
        notices += out_orders.pop("notices")
    out = {"file": str(path), "channel": s.name, "unit": s.unit, "fs_hz": s.fs_hz, "n_samples": int(x.size),
           "t_start_s": float(t_start_s), "window_s": x.size / s.fs_hz, "df_hz": spec.df_hz, "window": window,
           "mesh_frequency_hz": gmf, "shaft_frequencies_hz": shafts, "speed_rpm": speed_used, **speed_info,
           "shaft_names": hints.get("shaft_names", {}) if teeth is None else {},
           "peaks": [row(p) for p in peaks], "lines": lines, "unlabelled_peaks": [row(p) for p in unlabelled],
           "warnings": warnings, "notices": notices, "status": hints.get("status")}
    if orders:
        out["orders"] = out_orders
    return s, spec, peaks, out


def order_analysis(path, s, x, fs_arg, gmf, shafts, *, speed_channel=None, tacho_channel=None, pulses_per_rev=1,
                   n_sidebands=3, n_shaft_harmonics=6) -> dict:
    """The ``orders`` block of ``spectrum --orders``: the steady window ``x`` of signal ``s`` resampled to the
    angle of shaft f1 (speed profile from a speed channel [rad/s], a tacho channel, else the constant f1), its
    gear lines fitted in orders, the time-synchronous average and the condition indicators of that shaft."""
    from gearbox_mbs.post import signal as sig
    from gearbox_mbs.post.field_data import read_signal
    if gmf is None or "f1" not in shafts:
        raise ParameterError("--orders", True, "needs the gear (--teeth Z --speed-rpm N, or a results file)")
    if speed_channel is not None and tacho_channel is not None:
        raise ParameterError("--tacho-channel", tacho_channel, "give either --speed-channel or --tacho-channel")
    teeth = int(round(gmf / shafts["f1"]))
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
    return {"speed_profile": source, "samples_per_rev": spr, "n_revolutions": n_rev, "teeth": teeth,
            "lines": rows, "tsa_rms": float(np.sqrt(np.mean((tsa - tsa.mean()) ** 2))), "fm0": ci.fm0,
            "fm4": ci.fm4, "na4": ci.na4, "m6a": ci.m6a, "m8a": ci.m8a, "ser": ci.ser, "notices": list(fit.notes)}


def _check_window(window) -> None:
    """``--window``: a scipy.signal window that needs no parameter, else a ParameterError naming the option."""
    import scipy.signal
    try:
        scipy.signal.get_window(window, 8, fftbins=True)
    except (ValueError, TypeError) as err:
        raise ParameterError("--window", window, "must be a scipy.signal window name that needs no parameter, "
                             f"e.g. hann, flattop, boxcar, hamming, blackmanharris (scipy: {err})") from None


def run(args) -> int:
    from gearbox_mbs.io import check_output_paths
    check_output_paths(**{"--plot": args.plot, "--waterfall": args.waterfall})
    if args.segment is not None and not args.waterfall:      # would be ignored silently
        raise ParameterError("--segment", args.segment, "only sets the waterfall: give --waterfall FILE.png too")
    if args.speed_channel is not None and not (args.waterfall or args.orders):
        raise ParameterError("--speed-channel", args.speed_channel,
                             "only sets the waterfall or the order analysis: give --waterfall FILE.png or --orders")
    for option, value in (("--tacho-channel", args.tacho_channel), ("--pulses-per-rev", args.pulses_per_rev)):
        if value not in (None, 1) and not args.orders:
            raise ParameterError(option, value, "only sets the order analysis: give --orders too")
    from gearbox_mbs.post import signal as sig
    s, spec, peaks, out = analyse(args.file, channel=args.channel, fs_hz=args.fs, teeth=args.teeth,
                                  speed_rpm=args.speed_rpm, mate_teeth=args.mate_teeth, t_start_s=args.t_start,
                                  window=args.window, n_peaks=args.n_peaks, threshold_db=args.threshold_db,
                                  fmax_hz=args.fmax, speed_tolerance_pct=args.speed_tolerance,
                                  label_tol_hz=args.label_tol, speed_exact=args.speed_exact,
                                  n_sidebands=args.sidebands, n_shaft_harmonics=args.shaft_harmonics,
                                  orders=args.orders, speed_channel=args.speed_channel,
                                  tacho_channel=args.tacho_channel, pulses_per_rev=args.pulses_per_rev)
    # the waterfall's options (--segment, --speed-channel) are checked before any figure is written
    waterfall = _waterfall_figure(args, s) if args.waterfall else None
    if args.plot:
        from gearbox_mbs.io import save_figure_atomic
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        marks = [(r["frequency_hz"], r["label"]) for r in out["lines"] if not r["below_floor"]]
        fig = sig.spectrum_figure(spec, peaks, unit=s.unit, title=f"{s.name} ({args.file})", fmax_hz=args.fmax,
                                  db=not args.linear, lines=marks)
        save_figure_atomic(fig, args.plot)
        plt.close(fig)
        out["plot"] = str(args.plot)
    if waterfall is not None:
        import matplotlib.pyplot as plt
        from gearbox_mbs.io import save_figure_atomic
        save_figure_atomic(waterfall, args.waterfall)
        plt.close(waterfall)
        out["waterfall"] = str(args.waterfall)
    if args.json:
        from gearbox_mbs.cli import emit_json
        emit_json(out)
        return 0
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
        shown = [r for r in out["lines"] if not r["below_floor"]]
        print(f"gear lines (least-squares fit; {len(out['lines']) - len(shown)} more within "
              f"{sig.FLOOR_MARGIN_DB:g} dB of the noise floor not shown):")
        print(f"{'label':>16} {'frequency [Hz]':>15} {'amplitude' + unit:>18} {'SNR [dB]':>9}")
        for r in shown:
            flag = "" if r["resolved"] else "  (not resolved from a neighbour)"
            print(f"{r['label']:>16} {r['frequency_hz']:15.4f} {r['amplitude']:18.6g} {r['snr_db']:9.1f}{flag}")
    if out["unlabelled_peaks"]:
        print("largest lines the gear lines do not explain:")
        for r in out["unlabelled_peaks"]:
            print(f"{'-':>16} {r['frequency_hz']:15.4f} {r['amplitude']:18.6g}")
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _waterfall_figure(args, s):
    """Short-time spectra of the whole record (not only the steady part) as a figure; order axis with a speed."""
    import math

    import matplotlib
    matplotlib.use("Agg")

    from gearbox_mbs.post import signal as sig
    from gearbox_mbs.post.field_data import read_signal
    seg = args.segment if args.segment is not None else s.duration_s / 16
    seg = check_real("--segment", seg, 0.0, s.duration_s, lo_open=True, unit="s")
    speed_hz = None
    if args.speed_channel:
        sp = read_signal(args.file, channel=args.speed_channel, fs_hz=args.fs)
        if sp.values.size != s.values.size:
            raise ParameterError("--speed-channel", args.speed_channel,
                                 f"must be sampled like {s.name!r} ({s.values.size} samples)")
        speed_hz = sp.values / (2 * math.pi)   # rad/s → Hz (results contract: speed.<shaft> in rad/s)
    wf = sig.waterfall(s.values, s.fs_hz, segment_s=seg, speed_hz=speed_hz, t0_s=s.t0_s)
    fig = wf.figure(orders=speed_hz is not None, fmax_hz=args.fmax)
    fig.axes[0].set_title(f"{s.name}: short-time spectra ({seg:.3g} s slices)")
    return fig
