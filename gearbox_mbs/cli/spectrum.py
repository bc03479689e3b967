"""``gearbox-mbs spectrum FILE``: labelled amplitude spectrum of a results file or a measured recording."""

from __future__ import annotations

import sys

from gearbox_mbs.errors import ParameterError, check_int, check_real


def add_arguments(p) -> None:
    p.add_argument("file", metavar="FILE", help="results .npz or measured .csv/.wav/.mat/.uff/.tdms")
    p.add_argument("--channel", default=None, help="channel/column/variable name or index")
    p.add_argument("--fs", type=float, default=None, metavar="HZ", help="sampling rate if the file has none")
    p.add_argument("--teeth", type=int, default=None, metavar="Z", help="teeth of the gear whose speed is given")
    p.add_argument("--speed-rpm", type=float, default=None, metavar="N", help="speed of that gear [rpm]")
    p.add_argument("--mate-teeth", type=int, default=None, metavar="Z2",
                   help="teeth of the mating gear (adds its shaft lines f2 = f1·Z/Z2)")
    p.add_argument("--speed-tolerance", type=float, default=0.0, metavar="PCT",
                   help="speed only known to ±PCT %%: take the GMF from the strongest line within that band")
    p.add_argument("--label-tol", type=float, default=None, metavar="HZ",
                   help="largest distance of a line from a gear line it is labelled as (default 0.2·Δf)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="start of the steady state [s] (default: a results file's steady_start, else 0)")
    p.add_argument("--window", default="hann", help="scipy.signal window (hann, flattop, boxcar, …)")
    p.add_argument("--n-peaks", type=int, default=20, help="number of lines reported")
    p.add_argument("--threshold-db", type=float, default=50.0, help="ignore lines this far below the largest")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ", help="upper frequency of the search")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="write the spectrum figure")
    p.add_argument("--waterfall", default=None, metavar="FILE.png",
                   help="also write the short-time spectra (run-up/run-down) as a colour map")
    p.add_argument("--segment", type=float, default=None, metavar="S",
                   help="slice length of the waterfall [s] (default: 1/16 of the record)")
    p.add_argument("--speed-channel", default=None, metavar="NAME",
                   help="speed channel of the same file [rad/s] (results: speed.<shaft>) for an order axis")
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
    else from a results file's metadata (:func:`gearbox_mbs.field_data.results_hints`)."""
    from gearbox_mbs.field_data import results_hints
    gmf, shafts = gear_frequencies(teeth, speed_rpm, mate_teeth)
    hints = results_hints(path)
    if gmf is None and "mesh_frequency_hz" in hints:     # a results file knows its operating point
        gmf, shafts = hints["mesh_frequency_hz"], dict(hints.get("shaft_frequencies_hz", {}))
        speed_rpm = hints.get("speed_rpm")
    return gmf, shafts, speed_rpm, hints


def analyse(path, *, channel=None, fs_hz=None, teeth=None, speed_rpm=None, mate_teeth=None, t_start_s=None,
            window="hann", n_peaks=20, threshold_db=50.0, fmax_hz=None, speed_tolerance_pct=0.0, label_tol_hz=None):
    """Read, cut, transform and label → (signal, spectrum, peaks, result dict).

    With ``speed_tolerance_pct`` > 0 [%] the mesh frequency (and with it every shaft frequency) is taken
    from the strongest line within that band around the nominal GMF.
    """
    from gearbox_mbs import signal as sig
    from gearbox_mbs.field_data import read_signal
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
    gmf, shafts, speed_rpm, hints = operating_point(path, teeth, speed_rpm, mate_teeth)
    s = read_signal(path, channel=channel, fs_hz=fs_hz)
    if t_start_s is None:
        t_start_s = hints.get("t_steady_s", 0.0)
    else:   # not before the record (0, or its first sample if that is earlier), not after its last sample
        t_last = s.t0_s + (s.values.size - 1) / s.fs_hz
        t_start_s = check_real("--t-start", t_start_s, min(0.0, s.t0_s), t_last, unit="s")
    x = sig.steady_window(s.values, s.fs_hz, t_start_s, t0_s=s.t0_s)
    spec = sig.amplitude_spectrum(x, s.fs_hz, window)
    peaks = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax_hz)
    speed_rpm_used = speed_rpm
    if gmf is not None and tol > 0 and speed_rpm is not None:
        ratio = sig.refine_line_frequency(spec, gmf, tol / 100.0).frequency_hz / gmf
        gmf, shafts = gmf * ratio, {k: v * ratio for k, v in shafts.items()}
        speed_rpm_used = speed_rpm * ratio
    warnings = []
    if shafts and spec.df_hz > 0.5 * min(shafts.values()):
        warnings.append(f"frequency resolution {spec.df_hz:.3g} Hz is too coarse for the shaft lines "
                        f"({min(shafts.values()):.3g} Hz): only k×GMF is labelled; use a longer steady window")
        shafts_lab = {}
    else:
        shafts_lab = shafts
    if gmf is not None:
        peaks = sig.label_peaks(peaks, gmf, shafts_lab, df_hz=spec.df_hz, tol_hz=label_tol_hz)

    def row(p):
        r = {"frequency_hz": p.frequency_hz, "amplitude": p.amplitude, "label": p.label}
        if "f1" in shafts:
            r["order"] = p.frequency_hz / shafts["f1"]
        return r
    out = {"file": str(path), "channel": s.name, "unit": s.unit, "fs_hz": s.fs_hz, "n_samples": int(x.size),
           "t_start_s": float(t_start_s), "window_s": x.size / s.fs_hz, "df_hz": spec.df_hz, "window": window,
           "mesh_frequency_hz": gmf, "shaft_frequencies_hz": shafts, "speed_rpm": speed_rpm_used,
           "shaft_names": hints.get("shaft_names", {}) if teeth is None else {},
           "peaks": [row(p) for p in peaks], "warnings": warnings}
    return s, spec, peaks, out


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
    for option, value in (("--segment", args.segment), ("--speed-channel", args.speed_channel)):
        if value is not None and not args.waterfall:      # would be ignored silently
            raise ParameterError(option, value, "only sets the waterfall: give --waterfall FILE.png too")
    s, spec, peaks, out = analyse(args.file, channel=args.channel, fs_hz=args.fs, teeth=args.teeth,
                                  speed_rpm=args.speed_rpm, mate_teeth=args.mate_teeth, t_start_s=args.t_start,
                                  window=args.window, n_peaks=args.n_peaks, threshold_db=args.threshold_db,
                                  fmax_hz=args.fmax, speed_tolerance_pct=args.speed_tolerance,
                                  label_tol_hz=args.label_tol)
    # the waterfall's options (--segment, --speed-channel) are checked before any figure is written
    waterfall = _waterfall_figure(args, s) if args.waterfall else None
    if args.plot:
        from gearbox_mbs import signal as sig
        from gearbox_mbs.io import save_figure_atomic
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig = sig.spectrum_figure(spec, peaks, unit=s.unit, title=f"{s.name} ({args.file})", fmax_hz=args.fmax)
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
        rpm = f" ({out['speed_rpm']:.5g} rpm)" if out["speed_rpm"] else ""
        names = out["shaft_names"]
        sh = ", ".join(f"{k} = {v:.4g} Hz" + (f" ({names[k]})" if k in names else "")
                       for k, v in out["shaft_frequencies_hz"].items())
        print(f"GMF = {out['mesh_frequency_hz']:.6g} Hz{rpm}, {sh}")
    for w in out["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print(f"{'frequency [Hz]':>15} {'amplitude' + unit:>18}  label")
    for p in peaks:
        print(f"{p.frequency_hz:15.4f} {p.amplitude:18.6g}  {p.label or '-'}")
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _waterfall_figure(args, s):
    """Short-time spectra of the whole record (not only the steady part) as a figure; order axis with a speed."""
    import math

    import matplotlib
    matplotlib.use("Agg")

    from gearbox_mbs import signal as sig
    from gearbox_mbs.field_data import read_signal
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
