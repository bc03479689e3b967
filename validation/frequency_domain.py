"""Frequency domain of the seed 002/003 gearbox: modes, Campbell diagram, harmonic sweep, ERP, and the harmonic
GMF lines against the time-domain linear formulation. The write-up is validation/frequency_domain.md.

Each part prints Markdown tables and writes its figures to validation/figures/freq_*.png (and its numbers to
``--out``/<part>.json). Run one part at a time (each is one heavy process)::

    python validation/frequency_domain.py modes       [--level full] [--housing rigid|coarse]
    python validation/frequency_domain.py campbell    [--level full]
    python validation/frequency_domain.py harmonic    [--level full] [--housing coarse]
    python validation/frequency_domain.py time        [--level full] [--speeds 300,600,900] [--steps-per-mesh 160]
    python validation/frequency_domain.py convergence [--level full]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.io import save_figure_atomic

HERE = Path(__file__).resolve().parent
FIG = HERE / "figures"
LINES = ("1xGMF", "2xGMF", "3xGMF", "4xGMF")
CHANNELS = ("mesh_force.pinion-gear.L", "mesh_force.pinion-gear.R", "dte.pinion-gear.L", "bearing_force.input-fixed.y",
            "bearing_force.input-fixed.z", "bearing_force.output-a.x", "bearing_force.output-b.y", "torque.input")


def _state(level: str, housing: str, element: str | None = None, points_per_cycle=None, speed_rpm=None):
    from gearbox_mbs.frequency.linearisation import linear_model, loaded_state

    h = None
    if housing != "rigid":
        from gearbox_mbs.fem.housing import load_housing

        h = load_housing(housing, element=element or "tet10")
    sc = baseline.scenario(level)
    if speed_rpm is not None:
        sc = sc.with_(speed_rpm=speed_rpm)
    t0 = time.perf_counter()
    m = linear_model(baseline.gearbox(level), sc, housing=h)
    t1 = time.perf_counter()
    st = loaded_state(m, points_per_cycle)
    return st, dict(assemble_s=t1 - t0, static_s=time.perf_counter() - t1, n_dof=m.n, grid=st.n_grid)


def _save(args, part: str, obj):
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{part}.json").write_text(json.dumps(obj, indent=1, default=float))


def part_modes(args):
    import matplotlib.pyplot as plt

    from gearbox_mbs.frequency.modes import modes_at, modes_figure

    st, info = _state(args.level, args.housing)
    t0 = time.perf_counter()
    md = modes_at(st, None, args.n)
    info["modes_s"] = time.perf_counter() - t0
    print(f"## modes, {args.level}, housing {args.housing}: {info}")
    print("| # | f [Hz] | ζ [-] | moves (kinetic share) | spring (strain share) | energy: dominant |")
    print("|---:|---:|---:|---|---|---|")
    kin, stn, dom = md.dominant("kinetic"), md.dominant("strain"), md.dominant()
    for j, (f, z) in enumerate(zip(md.f_hz, md.damping_ratio)):
        print(f"| {j + 1} | {f:.2f} | {z:.4f} | {kin[j][0]} ({kin[j][1]:.2f}) | {stn[j][0]} ({stn[j][1]:.2f}) | "
              f"{dom[j][0]} ({dom[j][1]:.2f}) |")
    fig = modes_figure(md, 24)
    save_figure_atomic(fig, FIG / f"freq_modes_{args.housing}.png", dpi=110)
    plt.close(fig)
    _save(args, f"modes_{args.housing}", dict(info=info, **md.as_dict()))


def part_campbell(args):
    import matplotlib.pyplot as plt

    from gearbox_mbs.frequency.campbell import campbell, campbell_figure, crossing_table

    st, info = _state(args.level, args.housing)
    t0 = time.perf_counter()
    cb = campbell(st, np.linspace(0, 1500, 31), n_modes=24)
    info["campbell_s"] = time.perf_counter() - t0
    print(f"## Campbell, {args.level}: {info}")
    split = cb.f_hz[-1] - cb.f_hz[0]
    print("largest change of a followed frequency 0 → 1500 rpm [Hz]:", float(np.nanmax(np.abs(split))))
    print(crossing_table(dataclass_filter(cb, "1xGMF", 1200.0)))
    fig = campbell_figure(cb, 2200.0)
    save_figure_atomic(fig, FIG / "freq_campbell.png", dpi=110)
    plt.close(fig)
    _save(args, "campbell", dict(info=info, **cb.as_dict()))


def dataclass_filter(cb, excitation: str, rpm_max: float):
    """``cb`` with only the crossings of ``excitation`` below ``rpm_max`` [1/min]."""
    import dataclasses

    return dataclasses.replace(cb, crossings=[c for c in cb.crossings
                                              if c["excitation"] == excitation and c["speed_rpm"] <= rpm_max])


def part_harmonic(args):
    import matplotlib.pyplot as plt

    from gearbox_mbs.frequency.harmonic import colour_map_figure, harmonic_sweep, order_cut_figure
    from gearbox_mbs.frequency.modes import modes_at
    from gearbox_mbs.frequency.radiation import SurfaceRadiation

    t_all = time.perf_counter()
    st, info = _state(args.level, args.housing)
    speeds = np.linspace(50, 1200, 200)
    res = {}
    for method in ("periodic", "first-order"):
        t0 = time.perf_counter()
        res[method] = harmonic_sweep(st, speeds, method=method)
        info[f"sweep_{method}_s"] = time.perf_counter() - t0
    info["total_periodic_s"] = time.perf_counter() - t_all - info["sweep_first-order_s"]
    sw = res["periodic"]
    print(f"## harmonic, {args.level}, housing {args.housing}: {info}")
    print("contact lost at", int(sw.contact_lost.sum()), "speeds; least slice-force ratio",
          float(sw.min_slice_force_ratio.min()))
    for ch in [c for c in sw.channels if c.startswith(("mesh_force", "housing_acc.seat-output-a", "erp"))]:
        for lab in LINES:
            a = sw.amplitude(ch, lab)
            k = int(np.argmax(a))
            b = res["first-order"].amplitude(ch, lab)
            print(f"{ch} {lab}: max {a[k]:.4g} at {speeds[k]:.0f} rpm; first-order there {b[k]:.4g} "
                  f"({100 * (b[k] / a[k] - 1):+.1f} %)")
    chans = [c for c in sw.channels if c.startswith(("mesh_force.", "dte.pinion-gear.L", "bearing_force.input-fixed",
                                                      "housing_acc.seat-input-fixed", "erp"))]
    fig = order_cut_figure(sw, chans)
    save_figure_atomic(fig, FIG / "freq_order_cuts.png", dpi=100)
    plt.close(fig)
    nat = modes_at(st, None, 40).f_hz
    for ch, name in (("mesh_force.pinion-gear.L", "freq_map_mesh_force.png"),
                     ("housing_acc.seat-input-fixed.y", "freq_map_housing_acc.png")):
        if ch in sw.channels:
            fig = colour_map_figure(sw, ch, nat)
            save_figure_atomic(fig, FIG / name, dpi=100)
            plt.close(fig)
    if sw.erp_peak is not None:
        i, j, p_tri = sw.erp_peak
        rad = SurfaceRadiation.of_housing(st.model.housing)
        fig = rad.figure(p_tri, f"ERP {p_tri.sum():.3g} W at {speeds[i]:.0f} rpm, {sw.lines[j].label} "
                                f"({sw.frequency_hz()[i, j]:.0f} Hz)")
        save_figure_atomic(fig, FIG / "freq_erp_surface.png", dpi=100)
        plt.close(fig)
        print("ERP regions (all speeds and lines):", sw.erp_regions)
        print("loudest:", speeds[i], sw.lines[j].label, float(p_tri.sum()), "W;",
              {k: v / p_tri.sum() for k, v in rad.region_power(p_tri).items()})
    _save(args, f"harmonic_{args.housing}", dict(info=info, periodic=sw.as_dict(),
                                                 first_order=res["first-order"].as_dict()))


def part_time(args):
    from gearbox_mbs.frequency.harmonic import harmonic_sweep
    from gearbox_mbs.post.signal import fit_gear_lines
    from gearbox_mbs.simulation import Simulation

    speeds = [float(s) for s in args.speeds.split(",")]
    st, info = _state(args.level, args.housing)
    sws = {m: harmonic_sweep(st, speeds, method=m) for m in ("periodic", "first-order")}
    gb, sc0 = baseline.gearbox(args.level), baseline.scenario(args.level)
    rows, out = [], {}
    for i, rpm in enumerate(speeds):
        sc = sc0.with_(speed_rpm=rpm, t_end=args.t_end, steady_start=args.t_end - args.window,
                       solver=sc0.solver.with_(steps_per_mesh=args.steps_per_mesh, spectral_radius=1.0))
        t0 = time.perf_counter()
        res = Simulation(gb, sc, housing=args.housing, formulation="linear", quiet=True).run()
        wall = time.perf_counter() - t0
        m = res.time > args.t_end - args.window
        cf = min(float(res[k][m].min()) for k in res.channels if k.startswith("contact_fraction."))
        gmf = rpm / 60 * 25
        out[rpm] = dict(wall_s=wall, steps=res.stats["steps"], min_contact_fraction=cf, lines={})
        for ch in CHANNELS:
            fit = fit_gear_lines(res.time, res[ch], gmf, {"f1": rpm / 60, "f2": rpm / 60 * 25 / 32},
                                 t_start_s=args.t_end - args.window, n_harmonics=4)
            lab = list(fit.labels)
            td = [float(fit.amplitude[lab.index(x)]) for x in LINES]
            fd = {mth: [float(abs(sw.channels[ch][i, h])) for h in range(4)] for mth, sw in sws.items()}
            out[rpm]["lines"][ch] = dict(time=td, **fd)
            rows.append((rpm, ch, td, fd["periodic"], fd["first-order"]))
        print(f"{rpm:.0f} rpm: time domain {wall:.0f} s ({res.stats['steps']} steps), least contact fraction {cf}")
    print("| speed [rpm] | channel | line | time domain | harmonic (periodic) | diff [%] | first-order diff [%] |")
    print("|---:|---|---|---:|---:|---:|---:|")
    for rpm, ch, td, fd, fo in rows:
        for h, lab in enumerate(LINES):
            print(f"| {rpm:.0f} | {ch} | {lab} | {td[h]:.4g} | {fd[h]:.4g} | {100 * (fd[h] / td[h] - 1):+.1f} | "
                  f"{100 * (fo[h] / td[h] - 1):+.1f} |")
    _figure_time(out, speeds)
    _save(args, f"time_{args.housing}", dict(info=info, runs=out, t_end=args.t_end, window=args.window,
                                             steps_per_mesh=args.steps_per_mesh))


def _figure_time(out, speeds):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(speeds), figsize=(4.2 * len(speeds), 4.2), sharey=True, squeeze=False)
    for ax, rpm in zip(axes[0], speeds):
        for c, (ch, d) in enumerate(out[rpm]["lines"].items()):
            for h in range(4):
                ratio = d["periodic"][h] / d["time"][h]
                ax.plot(h + 1 + 0.06 * (c - 3.5), ratio, "o", color=f"C{c}", ms=4, label=ch if h == 0 else None)
                ax.plot(h + 1 + 0.06 * (c - 3.5), d["first-order"][h] / d["time"][h], "x", color=f"C{c}", ms=4)
        ax.axhspan(0.95, 1.05, color="0.9", zorder=0)
        ax.set_xticks([1, 2, 3, 4])
        ax.set_xticklabels(LINES)
        ax.set_title(f"{rpm:.0f} rpm")
        ax.set_ylim(0.7, 1.3)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("harmonic / time domain [-]  (o periodic, x first-order)")
    axes[0, -1].legend(fontsize=6, loc="upper right")
    fig.suptitle("GMF-line amplitudes: harmonic sweep against the time-domain linear formulation (band ±5 %)")
    fig.tight_layout()
    save_figure_atomic(fig, FIG / "freq_vs_time.png", dpi=100)
    plt.close(fig)


def part_convergence(args):
    from gearbox_mbs.frequency.harmonic import harmonic_sweep

    speeds = [300.0, 600.0, 900.0]
    ch = "mesh_force.pinion-gear.L"
    print("| points per cycle | static s | " + " | ".join(f"{int(s)} rpm {x}" for s in speeds for x in LINES[:2]) + " |")
    ref = None
    for ppc in (256, 512, 1024, 2048):
        st, info = _state(args.level, args.housing, points_per_cycle=ppc)
        sw = harmonic_sweep(st, speeds)
        a = np.abs(sw.channels[ch])
        print(f"| {ppc} | {info['static_s']:.1f} | " + " | ".join(f"{a[i, h]:.5g}" for i in range(3) for h in range(2))
              + " |")
        ref = st
    print("| K | sweep s | " + " | ".join(f"{int(s)} rpm {x}" for s in speeds for x in LINES) + " |")
    for K in (4, 6, 8, 12, 16):
        sw = harmonic_sweep(ref, speeds, n_coupled=K)
        a = np.abs(sw.channels[ch])
        print(f"| {K} | {sw.stats['wall_s']:.2f} | " + " | ".join(f"{a[i, h]:.5g}" for i in range(3) for h in range(4))
              + " |")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("part", choices=["modes", "campbell", "harmonic", "time", "convergence"])
    p.add_argument("--level", default="full")
    p.add_argument("--housing", default="rigid")
    p.add_argument("--n", type=int, default=30)
    p.add_argument("--speeds", default="300,600,900")
    p.add_argument("--steps-per-mesh", type=int, default=160)
    p.add_argument("--t-end", type=float, default=0.4)
    p.add_argument("--window", type=float, default=0.15)
    p.add_argument("--out", default="out/frequency_domain")
    args = p.parse_args()
    {"modes": part_modes, "campbell": part_campbell, "harmonic": part_harmonic, "time": part_time,
     "convergence": part_convergence}[args.part](args)


if __name__ == "__main__":
    main()
