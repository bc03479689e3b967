"""Benchmark: the linear against the nonlinear formulation of the seed 002/003 gearbox, interleaved.

Runs the same model (default: the seed's fidelity — shafts of 100/106 elements, 20 slices per half —
1.5 s at 40 steps per mesh period) in both formulations, alternating linear / nonlinear ``--repeat`` times
(A B A B: the machine is shared, so both see the same load), and prints per run the wall time (build and
integration), ms per step, Newton iterations per step and Jacobian evaluations, then the medians and the
ratio nonlinear ÷ linear per step. ``uptime`` is printed before and after.

Usage::

    python validation/perf/linear_gearbox.py                          # rigid housing, full level, 1.5 s
    python validation/perf/linear_gearbox.py --housing full           # + the 61k-node housing (reduced, cached)
    python validation/perf/linear_gearbox.py --nonlinear-t-end 0.3    # shorter nonlinear runs (per-step ratio)
"""

from __future__ import annotations

import argparse
import statistics
import time

from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.simulation import Simulation
from bench import uptime  # noqa: E402  (validation/perf/bench.py, beside this script)


def one_run(formulation: str, gb, sc, housing: str, element: str | None) -> dict:
    t0 = time.perf_counter()
    sim = Simulation(gb, sc, housing=housing, housing_element=element, formulation=formulation, quiet=True)
    sim.build()
    t1 = time.perf_counter()
    res = sim.run()
    t2 = time.perf_counter()
    st = res.stats
    steps = max(st["steps"], 1)
    return dict(formulation=formulation, status=res.status, build_s=t1 - t0, run_s=t2 - t1,
                simulated_s=float(res.time[-1]), ms_per_step=st["ms_per_step"],
                newton_per_step=st["newton_iterations"] / steps, jacobians=st["jacobians"],
                n_dof=st.get("n_solved") or len(sim.model.mbs.systemData.GetODE2Coordinates()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="baseline")
    ap.add_argument("--level", default="full", choices=("test", "coarse", "full"))
    ap.add_argument("--housing", default="rigid", choices=("rigid", "coarse", "full"))
    ap.add_argument("--housing-element", default=None, choices=("tet4", "tet10"))
    ap.add_argument("--t-end", type=float, default=None, help="simulated time of the linear runs [s]")
    ap.add_argument("--nonlinear-t-end", type=float, default=None, help="simulated time of the nonlinear runs [s]")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args(argv)
    mod = load_scenario(args.scenario)
    gb, sc = mod.gearbox(args.level), mod.scenario(args.level)
    sc_lin = sc if args.t_end is None else sc.with_(t_end=args.t_end, steady_start=None)
    sc_nl = sc_lin if args.nonlinear_t_end is None else sc.with_(t_end=args.nonlinear_t_end, steady_start=None)
    print("before:", uptime())
    # warm-up (numba compile, housing reduction cache) outside the timing
    one_run("linear", gb, sc.with_(t_end=0.01, steady_start=None), args.housing, args.housing_element)
    one_run("nonlinear", gb, sc.with_(t_end=0.01, steady_start=None), args.housing, args.housing_element)
    rows = []
    for _ in range(args.repeat):
        for f, s in (("linear", sc_lin), ("nonlinear", sc_nl)):
            r = one_run(f, gb, s, args.housing, args.housing_element)
            rows.append(r)
            print(f"{f:10s} {r['status']:6s} dof {r['n_dof']:5d}  build {r['build_s']:6.2f} s  run {r['run_s']:7.2f} s "
                  f"for {r['simulated_s']:.3g} s simulated  {r['ms_per_step']:7.3f} ms/step  "
                  f"{r['newton_per_step']:.2f} Newton/step  {r['jacobians']} Jacobians", flush=True)
    print("after:", uptime())
    med = {f: statistics.median(r["ms_per_step"] for r in rows if r["formulation"] == f) for f in ("linear", "nonlinear")}
    wall = {f: statistics.median(r["build_s"] + r["run_s"] for r in rows if r["formulation"] == f)
            for f in ("linear", "nonlinear")}
    lin_sim = sc_lin.t_end
    print(f"median ms/step: linear {med['linear']:.3f}, nonlinear {med['nonlinear']:.3f} → nonlinear ÷ linear "
          f"{med['nonlinear'] / med['linear']:.1f}×")
    print(f"linear: {wall['linear']:.1f} s wall for {lin_sim:g} s simulated (wall ÷ simulated "
          f"{wall['linear'] / lin_sim:.1f}); nonlinear {wall['nonlinear']:.1f} s for {sc_nl.t_end:g} s")


if __name__ == "__main__":
    main()
