"""Linear against nonlinear formulation of the same gearbox: mean values and spectral lines per channel.

Runs each bundled scenario with both formulations (same parameters, same mesh laws) and prints, per
channel, the mean and the GMF / shaft-line amplitudes of the steady window (least-squares line fit of
:func:`gearbox_mbs.post.signal.fit_gear_lines`, so neighbouring lines do not leak) with the relative difference.
The write-up is validation/linear_formulation.md.

Usage::

    python validation/linear_formulation.py --cases baseline,tilt_0p03deg --level coarse --t-end 0.6
    python validation/linear_formulation.py --cases baseline --level full --t-end 1.5 --housing coarse
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.post.signal import fit_gear_lines
from gearbox_mbs.simulation import Simulation

CHANNEL_PREFIXES = ("mesh_force.", "dte.", "bearing_force.", "housing_acc.")


def lines_of(res, channel: str, sc) -> dict:
    """Mean and line amplitudes {label: amplitude} of ``channel`` in the steady window."""
    meta = res.metadata
    fm = meta["mesh_frequency_hz"]
    ratios = meta["shaft_speed_ratios"]
    f_drive = sc.speed_rpm / 60.0
    shafts = {f"f_{name}": abs(r) * f_drive for name, r in ratios.items()}
    t, x = res.time, res[channel]
    fit = fit_gear_lines(t, x, fm, shafts, t_start_s=sc.steady_window_start, fmax_hz=2.2 * fm)
    m = t >= sc.steady_window_start
    out = {"mean": float(np.mean(x[m]))} if not channel.startswith("housing_acc.") else {}
    for lab, a in zip(fit.labels, fit.amplitude):
        if lab in ("1xGMF", "2xGMF") or lab.startswith("1xf_") or lab in ("1xGMF-1xf_output", "1xGMF+1xf_output"):
            out[lab] = float(a)
    return out


def compare(case: str, level: str, t_end: float | None, housing: str, element: str | None) -> dict:
    mod = load_scenario(case)
    gb, sc = mod.gearbox(level), mod.scenario(level)
    if t_end is not None:
        sc = sc.with_(t_end=t_end, steady_start=min(sc.steady_window_start, 0.5 * t_end))
    runs, info = {}, {}
    for f in ("linear", "nonlinear"):
        t0 = time.perf_counter()
        runs[f] = Simulation(gb, sc, housing=housing, housing_element=element, formulation=f, quiet=True).run()
        info[f] = dict(wall_s=time.perf_counter() - t0, status=runs[f].status,
                       newton_per_step=runs[f].stats["newton_iterations"] / max(runs[f].stats["steps"], 1))
    rows = []
    family_max = {}                      # (channel kind, quantity) → largest |value|: the scale of "negligible"
    for ch in sorted(runs["linear"].channels):
        if not ch.startswith(CHANNEL_PREFIXES):
            continue
        a, b = lines_of(runs["linear"], ch, sc), lines_of(runs["nonlinear"], ch, sc)
        for key in b:
            if key in a:
                scale = max(abs(b[key]), 1e-12)
                rows.append(dict(channel=ch, quantity=key, linear=a[key], nonlinear=b[key],
                                 rel_diff=(a[key] - b[key]) / scale))
                fam = (ch.split(".")[0], key if key == "mean" else "line")
                family_max[fam] = max(family_max.get(fam, 0.0), abs(b[key]))
    for row in rows:
        fam = (row["channel"].split(".")[0], row["quantity"] if row["quantity"] == "mean" else "line")
        # a value below 1e-3 of the largest of its kind (e.g. the radial force of a bearing the two meshes load
        # symmetrically, 0.005 N beside 5 kN) is round-off: its relative difference says nothing
        row["significant"] = abs(row["nonlinear"]) >= 1e-3 * family_max[fam]
    return dict(case=case, level=level, housing=housing, t_end=sc.t_end, runs=info, rows=rows)


def summary(result: dict) -> dict:
    """Largest |relative difference| per (channel kind, quantity) over the significant rows."""
    out = {}
    for row in result["rows"]:
        if not row["significant"]:
            continue
        key = f"{row['channel'].split('.')[0]} {row['quantity'] if row['quantity'] in ('mean', '1xGMF', '2xGMF') else 'shaft lines'}"
        if abs(row["rel_diff"]) > abs(out.get(key, (0.0, ""))[0]):
            out[key] = (row["rel_diff"], row["channel"])
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="baseline,tilt_0p03deg,eccentricity_0p2mm,crowning_tilt,coast")
    ap.add_argument("--level", default="coarse", choices=("test", "coarse", "full"))
    ap.add_argument("--t-end", type=float, default=None, help="simulated time [s] (default: the scenario's)")
    ap.add_argument("--housing", default="rigid", choices=("rigid", "coarse", "full"))
    ap.add_argument("--housing-element", default=None, choices=("tet4", "tet10"))
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args(argv)
    results = []
    for case in args.cases.split(","):
        r = compare(case, args.level, args.t_end, args.housing, args.housing_element)
        results.append(r)
        print(f"\n## {case} ({args.level}, housing {args.housing}, {r['t_end']:g} s)")
        for f, i in r["runs"].items():
            print(f"   {f}: {i['status']}, {i['wall_s']:.1f} s wall, {i['newton_per_step']:.2f} Newton iterations/step")
        print(f"   {'channel':38s} {'quantity':20s} {'linear':>12s} {'nonlinear':>12s} {'diff':>8s}")
        for row in r["rows"]:
            if row["significant"]:
                print(f"   {row['channel']:38s} {row['quantity']:20s} {row['linear']:12.5g} {row['nonlinear']:12.5g} "
                      f"{100 * row['rel_diff']:7.2f}%")
        print("   largest differences (significant values):")
        for key, (d, ch) in sorted(summary(r).items()):
            print(f"     {key:32s} {100 * d:7.3f}%  ({ch})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
