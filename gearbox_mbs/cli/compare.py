"""``gearbox-mbs compare SIM MEASURED``: simulated vs measured spectrum, line by line (table + overlay)."""

from __future__ import annotations

from pathlib import Path

from gearbox_mbs.errors import check_real


def add_arguments(p) -> None:
    p.add_argument("sim", metavar="SIM", help="simulated results .npz (or any readable signal file)")
    p.add_argument("measured", metavar="MEASURED", help="measured .csv/.wav/.mat/.uff/.tdms/.npz")
    p.add_argument("--channel", default=None, help="channel of SIM (default: first housing_acc.*)")
    p.add_argument("--measured-channel", default=None, help="channel/column/variable of MEASURED")
    p.add_argument("--fs", type=float, default=None, metavar="HZ", help="sampling rate of MEASURED if it has none")
    p.add_argument("--measured-scale", type=float, default=1.0, metavar="FACTOR",
                   help="multiply the measured values (e.g. 9.80665 for g → m/s², 1e-3 for mm/s² → m/s²)")
    p.add_argument("--teeth", type=int, default=None, metavar="Z", help="teeth of the gear whose speed is given")
    p.add_argument("--speed-rpm", type=float, default=None, metavar="N", help="speed of that gear in SIM [rpm]")
    p.add_argument("--mate-teeth", type=int, default=None, metavar="Z2", help="teeth of the mating gear")
    p.add_argument("--measured-speed-rpm", type=float, default=None, metavar="N",
                   help="speed of that gear in MEASURED if different [rpm]")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="steady state start in SIM [s] (default: its steady_start, else 0)")
    p.add_argument("--measured-t-start", type=float, default=0.0, metavar="S", help="same for MEASURED [s]")
    p.add_argument("--normalise", default="none", choices=["gmf", "rms", "none"],
                   help="amplitude normalisation of each spectrum")
    p.add_argument("--window", default="hann", help="scipy.signal window")
    p.add_argument("--n-peaks", type=int, default=20, help="lines kept per spectrum")
    p.add_argument("--threshold-db", type=float, default=40.0, help="ignore lines this far below the largest")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ", help="upper frequency of the comparison")
    p.add_argument("--tol", type=float, default=None, metavar="HZ", help="frequency tolerance for unlabelled lines")
    p.add_argument("--out", default=".", metavar="DIR", help="folder for compare_table.csv and compare_overlay.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")


_FIELDS = ["label", "sim_frequency_hz", "meas_frequency_hz", "frequency_error_hz", "frequency_error_pct",
           "sim_amplitude", "meas_amplitude", "level_difference_db", "matched", "meas_label"]


def run(args) -> int:
    from gearbox_mbs.cli.spectrum import gear_frequencies, operating_point
    from gearbox_mbs.compare import compare_signals
    from gearbox_mbs.field_data import read_signal
    from gearbox_mbs.io import save_csv_atomic, save_figure_atomic

    gmf, shafts, _, hints = operating_point(args.sim, args.teeth, args.speed_rpm, args.mate_teeth)
    t_start = args.t_start if args.t_start is not None else hints.get("t_steady_s", 0.0)
    gmf_m, shafts_m = gmf, shafts
    if args.measured_speed_rpm is not None:
        if args.teeth is None or args.speed_rpm is None:
            raise ValueError("--measured-speed-rpm needs --teeth Z and --speed-rpm N too")
        gmf_m, shafts_m = gear_frequencies(args.teeth, args.measured_speed_rpm, args.mate_teeth)
    scale = check_real("--measured-scale", args.measured_scale, 0.0, lo_open=True)
    sim = read_signal(args.sim, channel=args.channel)
    meas = read_signal(args.measured, channel=args.measured_channel, fs_hz=args.fs)
    if scale != 1.0:
        meas = meas.scaled(scale, unit=sim.unit or meas.unit)
    cmp = compare_signals(sim, meas, mesh_frequency_hz=gmf, shaft_frequencies_hz=shafts,
                          meas_mesh_frequency_hz=gmf_m, meas_shaft_frequencies_hz=shafts_m,
                          t_start_s=t_start, meas_t_start_s=args.measured_t_start, normalise=args.normalise,
                          window=args.window, n_peaks=args.n_peaks, threshold_db=args.threshold_db,
                          fmax_hz=args.fmax, tol_hz=args.tol)
    out_dir = Path(args.out)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"--out {out_dir}: exists and is not a folder")
    rows, summary = cmp.rows(), cmp.summary()
    table = save_csv_atomic(out_dir / "compare_table.csv", rows, _FIELDS)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = cmp.figure(fmax_hz=args.fmax)
    fig.axes[0].set_title(f"{Path(args.sim).name} vs {Path(args.measured).name}")
    png = save_figure_atomic(fig, out_dir / "compare_overlay.png")
    plt.close(fig)
    res = {"sim": {"file": str(args.sim), "channel": sim.name, "unit": sim.unit, "fs_hz": sim.fs_hz},
           "measured": {"file": str(args.measured), "channel": meas.name, "unit": meas.unit, "fs_hz": meas.fs_hz},
           "mesh_frequency_hz": gmf, "measured_mesh_frequency_hz": gmf_m, "shaft_frequencies_hz": shafts,
           **summary, "rows": rows, "table": str(table), "figure": str(png)}
    if args.json:
        from gearbox_mbs.cli import emit_json
        emit_json(res)
        return 0

    def f(v, fmt):
        return "-".rjust(int(fmt.split(".")[0] or 0)) if v is None else format(v, fmt)
    print(f"{'label':<14}{'f_sim [Hz]':>12}{'f_meas [Hz]':>12}{'Δf [Hz]':>9}{'Δf [%]':>8}"
          f"{'A_sim':>12}{'A_meas':>12}{'ΔL [dB]':>9}")
    for r in rows:
        print(f"{(r['label'] or '-'):<14}{f(r['sim_frequency_hz'], '12.3f')}{f(r['meas_frequency_hz'], '12.3f')}"
              f"{f(r['frequency_error_hz'], '9.3f')}{f(r['frequency_error_pct'], '8.2f')}"
              f"{f(r['sim_amplitude'], '12.4g')}{f(r['meas_amplitude'], '12.4g')}{f(r['level_difference_db'], '9.2f')}")
    print(f"{summary['n_matched']} matched lines; RMS level difference "
          f"{f(summary['rms_level_difference_db'], '.2f')} dB; "
          f"table {table}; figure {png}")
    return 0
