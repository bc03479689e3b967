"""``gearbox-mbs compare SIM MEASURED``: simulated vs measured spectrum, gear line by gear line (table + overlay).

Each file is analysed on its own terms: its own steady-state window, its own rig (``--teeth`` /
``--measured-teeth``) and speed (``--speed-rpm`` / ``--measured-speed-rpm``; a measured file's speed is
estimated from its gear lines unless ``--speed-exact``), lines compared by label and by order of each side's
own GMF; a force is not compared with an acceleration unless ``--allow-mixed-quantities``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from gearbox_mbs.errors import ParameterError, check_real


def add_arguments(p) -> None:
    p.add_argument("sim", metavar="SIM", help="simulated results .npz (or any readable signal file)")
    p.add_argument("measured", metavar="MEASURED", help="measured .csv/.wav/.mat/.uff/.tdms/.npz")
    p.add_argument("--channel", default=None, help="channel of SIM (default: first housing_acc.*)")
    p.add_argument("--measured-channel", default=None, help="channel/column/variable of MEASURED")
    p.add_argument("--fs", type=float, default=None, metavar="HZ", help="sampling rate of MEASURED if it has none")
    p.add_argument("--measured-scale", type=float, default=1.0, metavar="FACTOR",
                   help="multiply the measured values (e.g. 9.80665 for g → m/s² when the file does not say g)")
    p.add_argument("--teeth", type=int, default=None, metavar="Z", help="teeth of the gear whose speed is given")
    p.add_argument("--speed-rpm", type=float, default=None, metavar="N", help="speed of that gear in SIM [rpm]")
    p.add_argument("--mate-teeth", type=int, default=None, metavar="Z2", help="teeth of the mating gear")
    p.add_argument("--measured-teeth", type=int, default=None, metavar="Z",
                   help="teeth of that gear on the measured rig (default: --teeth)")
    p.add_argument("--measured-mate-teeth", type=int, default=None, metavar="Z2",
                   help="teeth of its mate on the measured rig (default: --mate-teeth, unless --measured-teeth)")
    p.add_argument("--measured-speed-rpm", type=float, default=None, metavar="N",
                   help="nominal speed of that gear in MEASURED [rpm] (default: --speed-rpm, estimated from the data)")
    p.add_argument("--speed-tolerance", type=float, default=2.0, metavar="PCT",
                   help="a measured file's speed is estimated within ±PCT %% of its nominal speed (default 2)")
    p.add_argument("--speed-exact", action="store_true", help="take the nominal speeds as exact (no estimate)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="steady state start in SIM [s] (default: its steady_start, else 0)")
    p.add_argument("--measured-t-start", type=float, default=None, metavar="S",
                   help="same for MEASURED [s] (default: its own steady_start if a results file, else 0)")
    p.add_argument("--normalise", default="none", choices=["gmf", "rms", "none"],
                   help="amplitude normalisation of each spectrum (gmf: by its own 1xGMF line)")
    p.add_argument("--allow-mixed-quantities", action="store_true",
                   help="compare channels of different quantities (e.g. a force with an acceleration) anyway")
    p.add_argument("--axis", default=None, choices=["order", "frequency"],
                   help="x axis of the overlay (default: order f/GMF when both GMFs are known)")
    p.add_argument("--window", default="hann", help="scipy.signal window")
    p.add_argument("--n-peaks", type=int, default=20, help="unexplained lines kept per spectrum")
    p.add_argument("--threshold-db", type=float, default=40.0, help="ignore lines this far below the largest")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ", help="upper frequency of the comparison")
    p.add_argument("--tol", type=float, default=None, metavar="HZ", help="frequency tolerance for unlabelled lines")
    p.add_argument("--out", default=".", metavar="DIR", help="folder for compare_table.csv and compare_overlay.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")


_FIELDS = ["label", "sim_frequency_hz", "meas_frequency_hz", "frequency_error_hz", "frequency_error_pct",
           "sim_order", "meas_order", "order_error", "sim_amplitude", "meas_amplitude", "level_difference_db",
           "sim_snr_db", "meas_snr_db", "below_floor", "matched", "meas_label"]


def _side(path, channel, fs_hz, teeth, speed_rpm, mate_teeth, t_start, *, exact, tolerance, t_option):
    """One file's signal and operating point: (signal, GMF, shafts, speed info, t_start, notices)."""
    from gearbox_mbs.cli.spectrum import operating_point, running_speed
    from gearbox_mbs.post.field_data import read_signal
    gmf, shafts, speed, hints = operating_point(path, teeth, speed_rpm, mate_teeth)
    s = read_signal(path, channel=channel, fs_hz=fs_hz)
    if t_start is None:
        ts = hints.get("t_steady_s", 0.0)
    else:   # within the record (as spectrum --t-start)
        ts = check_real(t_option, t_start, min(0.0, s.t0_s), s.t0_s + (s.values.size - 1) / s.fs_hz, unit="s")
    t, x = s.steady(ts)
    if hints.get("status", "ok") != "ok":
        print(f"gearbox-mbs compare: warning: the run in {path} is {hints['status']!r}, not 'ok' "
              f"({hints.get('status_message') or 'no message'}): its lines are what was computed, not the "
              "steady state", file=sys.stderr)
    from_results = teeth is None and "mesh_frequency_hz" in hints
    gmf, shafts, speed, info, notices = running_speed(t, x, gmf, shafts, speed, exact=exact or from_results,
                                                      tolerance_pct=tolerance)
    info["speed_rpm"] = speed
    if from_results:
        info["speed_source"] = "results file"
    return s, gmf, shafts, info, ts, [f"{Path(path).name}: {n}" for n in notices]


def run(args) -> int:
    from gearbox_mbs.post.compare import compare_signals
    from gearbox_mbs.io import save_csv_atomic, save_figure_atomic

    scale = check_real("--measured-scale", args.measured_scale, 0.0, lo_open=True)
    tol = check_real("--speed-tolerance", args.speed_tolerance, 0.0, 50.0, unit="%")
    if args.measured_speed_rpm is not None and (args.teeth is None and args.measured_teeth is None):
        raise ParameterError("--measured-speed-rpm", args.measured_speed_rpm, "needs --teeth or --measured-teeth")
    out_dir = Path(args.out)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"--out {out_dir}: exists and is not a folder")
    sim, gmf, shafts, sim_speed, t_start, notices = _side(
        args.sim, args.channel, None, args.teeth, args.speed_rpm, args.mate_teeth, args.t_start,
        exact=args.speed_exact, tolerance=tol, t_option="--t-start")
    # the measured rig: its own teeth and speed; a nominal speed the simulation's unless given
    m_teeth = args.measured_teeth if args.measured_teeth is not None else args.teeth
    m_mate = args.measured_mate_teeth if args.measured_mate_teeth is not None else \
        (args.mate_teeth if args.measured_teeth is None else None)
    m_rpm = args.measured_speed_rpm
    if m_rpm is None and m_teeth is not None and args.speed_rpm is not None:
        m_rpm = args.speed_rpm
        notices.append(f"{Path(args.measured).name}: no --measured-speed-rpm: the simulation's {m_rpm:g} rpm is "
                       "its nominal speed" + ("" if args.speed_exact else ", refined from its gear lines"))
    meas, gmf_m, shafts_m, meas_speed, m_t_start, more = _side(
        args.measured, args.measured_channel, args.fs, m_teeth, m_rpm, m_mate, args.measured_t_start,
        exact=args.speed_exact, tolerance=tol, t_option="--measured-t-start")
    notices += more
    if scale != 1.0:
        meas = meas.scaled(scale, unit=sim.unit or meas.unit)
    cmp = compare_signals(sim, meas, mesh_frequency_hz=gmf, shaft_frequencies_hz=shafts,
                          meas_mesh_frequency_hz=gmf_m, meas_shaft_frequencies_hz=shafts_m,
                          t_start_s=t_start, meas_t_start_s=m_t_start, normalise=args.normalise,
                          window=args.window, n_peaks=args.n_peaks, threshold_db=args.threshold_db,
                          fmax_hz=args.fmax, tol_hz=args.tol, allow_mixed_quantities=args.allow_mixed_quantities)
    notices = list(dict.fromkeys([*notices, *cmp.notices]))
    rows, summary = cmp.rows(), cmp.summary()
    table = save_csv_atomic(out_dir / "compare_table.csv", rows, _FIELDS)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = cmp.figure(fmax_hz=args.fmax, axis=args.axis)
    fig.axes[0].set_title(f"{Path(args.sim).name} vs {Path(args.measured).name}")
    png = save_figure_atomic(fig, out_dir / "compare_overlay.png")
    plt.close(fig)
    res = {"sim": {"file": str(args.sim), "channel": sim.name, "unit": sim.unit, "fs_hz": sim.fs_hz,
                   "t_start_s": t_start, **sim_speed},
           "measured": {"file": str(args.measured), "channel": meas.name, "unit": meas.unit, "fs_hz": meas.fs_hz,
                        "t_start_s": m_t_start, **meas_speed},
           "mesh_frequency_hz": gmf, "measured_mesh_frequency_hz": gmf_m, "shaft_frequencies_hz": shafts,
           "measured_shaft_frequencies_hz": shafts_m, **summary, "rows": rows, "table": str(table),
           "figure": str(png), "notices": notices}
    if args.json:
        from gearbox_mbs.cli import emit_json
        emit_json(res)
        return 0
    for n in notices:
        print(f"notice: {n}", file=sys.stderr)

    def f(v, fmt):
        return "-".rjust(int(fmt.split(".")[0] or 0)) if v is None else format(v, fmt)
    print(f"{'label':<14}{'f_sim [Hz]':>12}{'f_meas [Hz]':>12}{'Δf [%]':>8}{'o_sim':>9}{'o_meas':>9}"
          f"{'A_sim':>12}{'A_meas':>12}{'ΔL [dB]':>9}")
    for r in rows:
        print(f"{(r['label'] or '-'):<14}{f(r['sim_frequency_hz'], '12.3f')}{f(r['meas_frequency_hz'], '12.3f')}"
              f"{f(r['frequency_error_pct'], '8.2f')}{f(r['sim_order'], '9.4f')}{f(r['meas_order'], '9.4f')}"
              f"{f(r['sim_amplitude'], '12.4g')}{f(r['meas_amplitude'], '12.4g')}{f(r['level_difference_db'], '9.2f')}"
              + ("  (noise level on one side)" if r["below_floor"] else ""))
    print(f"{summary['n_matched']} matched lines; RMS level difference "
          f"{f(summary['rms_level_difference_db'], '.2f')} dB; "
          f"table {table}; figure {png}")
    return 0
