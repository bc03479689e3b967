"""Time-step convergence and shaft-damping dependence of the linear-vs-nonlinear difference of the GMF lines.

Runs one bundled scenario with both formulations at ``--steps`` time steps per mesh period (e.g. 40 and 80:
Δt halved on both), every shaft's material damping scaled by ``--beta-scale`` (0: undamped shafts), and prints,
per bearing (and housing) channel, the 1×GMF and 2×GMF line amplitudes of the steady window
(``validation/linear_formulation.py``'s least-squares line fit) and the relative difference linear − nonlinear at
each step size. A difference that shrinks with Δt is discretisation; one that stays is the model.

    cd validation
    PYTHONPATH=.. python linear_formulation_dt.py --case baseline --level coarse --t-end 0.6 --steps 40,80
    PYTHONPATH=.. python linear_formulation_dt.py --case coast --steps 40 --beta-scale 0
    PYTHONPATH=.. python linear_formulation_dt.py --case baseline --steps 40 --beta-scale 0 --housing coarse \
        --channels bearing_force.,housing_acc.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time

from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.simulation import Simulation
from linear_formulation import lines_of


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="baseline")
    ap.add_argument("--level", default="coarse", choices=("test", "coarse", "full"))
    ap.add_argument("--t-end", type=float, default=0.6)
    ap.add_argument("--steps", default="40,80", help="time steps per mesh period, comma-separated")
    ap.add_argument("--channels", default="bearing_force.", help="channel prefixes to print, comma-separated")
    ap.add_argument("--beta-scale", type=float, default=1.0, help="factor on every shaft's damping_beta")
    ap.add_argument("--housing", default="rigid", choices=("rigid", "coarse", "full"))
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    mod = load_scenario(args.case)
    gb, sc0 = mod.gearbox(args.level), mod.scenario(args.level)
    gb = gb.with_(shafts=tuple(s.with_(damping_beta=args.beta_scale * s.damping_beta) for s in gb.shafts))
    prefixes = tuple(p for p in args.channels.split(",") if p)
    sc0 = sc0.with_(t_end=args.t_end, steady_start=min(sc0.steady_window_start, 0.5 * args.t_end))
    out = {"uptime": [subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()], "runs": {}}
    print(out["uptime"][0], flush=True)
    table = {}
    for n in (int(v) for v in args.steps.split(",")):
        sc = sc0.with_(solver=sc0.solver.with_(steps_per_mesh=n))
        lines = {}
        for f in ("linear", "nonlinear"):
            t0 = time.perf_counter()
            res = Simulation(gb, sc, housing=args.housing, formulation=f, quiet=True).run()
            wall = time.perf_counter() - t0
            lines[f] = {ch: lines_of(res, ch, sc) for ch in res.channels if ch.startswith(prefixes)}
            out["runs"][f"{f}@{n}"] = dict(wall_s=wall, status=res.status, steps=res.stats["steps"])
            print(f"steps/mesh {n} {f}: {res.status}, {res.stats['steps']} steps, {wall:.0f} s", flush=True)
        table[n] = lines
    out["uptime"].append(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    out["lines"] = {str(n): v for n, v in table.items()}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    steps = sorted(table)
    print(f"\n{'channel':36s} {'line':6s} " + " ".join(f"{'lin@' + str(n):>10s} {'nl@' + str(n):>10s} {'diff':>7s}"
                                                   for n in steps))
    for ch in sorted(table[steps[0]]["linear"]):
        for lab in ("1xGMF", "2xGMF"):
            cells = []
            for n in steps:
                a, b = table[n]["linear"][ch].get(lab), table[n]["nonlinear"][ch].get(lab)
                if a is None or b is None or b == 0.0:
                    cells.append(" " * 30)
                    continue
                cells.append(f"{a:10.4g} {b:10.4g} {100 * (a / b - 1):6.2f}%")
            print(f"{ch:36s} {lab:6s} " + " ".join(cells))
    print(out["uptime"][-1])


if __name__ == "__main__":
    main()
