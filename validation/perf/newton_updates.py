"""Benchmark: Newton iterations per step against the Jacobian update rule, both formulations, interleaved.

Runs the seed 002/003 gearbox (default: the seed's fidelity, rigid housing) with Exudyn's modified Newton and
each update rule in turn (the nonlinear formulation on each shaft-node type of ``--nodes``: Lie-group or
Euler-parameter rotation coordinates) — the Jacobian recomputed when an iteration contracts the residual by less than
``newton_contractivity`` (0.5 is Exudyn's default), or at every step — and each relative Newton tolerance
(``--rtols``, default the SolverSettings one), and prints per run iterations per step,
Jacobians, ms per step, the steady GMF amplitude of the mesh force of the first half and the largest relative
difference of every mesh-force, DTE and bearing-force channel's mean and GMF line from the formulation's first case
(the answer must not move with the rule). Rounds repeat the whole list (A B C … A B C …); ``uptime`` before and after.

Usage::

    python validation/perf/newton_updates.py [--level full] [--t-end 0.3] [--nonlinear-t-end 0.25] [--rounds 2]
                                             [--rules 0.5,0.2,0.1,every] [--formulations linear,nonlinear]
                                             [--rtols 1e-6,1e-4] [--nodes lie-group,euler-parameters]
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

from bench import uptime  # noqa: E402  (validation/perf/bench.py, beside this script)
from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.simulation import Simulation



def rule_settings(rule: str) -> dict:
    """SolverSettings changes of a rule: a contractivity (e.g. '0.2') or 'every' (a Jacobian at every step)."""
    return dict(jacobian_every_step=True) if rule == "every" else dict(newton_contractivity=float(rule))


def one_run(formulation, gb, sc, rule, rtol=None, nodes=None):
    changes = rule_settings(rule) | ({} if rtol is None else dict(newton_rtol=rtol)) \
        | ({} if nodes is None else dict(rotation_nodes=nodes))
    sim = Simulation(gb, sc.with_(solver=sc.solver.with_(**changes)), formulation=formulation, quiet=True)
    res = sim.run()
    st = res.stats
    steps = max(st["steps"], 1)
    steady = res.time >= sc.steady_start
    gmf = res.info.mesh_frequency_hz
    # steady mean and GMF amplitude of every mesh-force, DTE and bearing-force channel (first column)
    answer = {}
    for name in sorted(res.channels):
        y = np.asarray(res.channels[name])[steady]
        y = y[:, 0] if y.ndim > 1 else y
        if name.startswith(("mesh_force.", "dte", "bearing_force.")) and y.size >= 8:
            answer[name] = (float(np.mean(y)), abs(line_component(res.time[steady], y, gmf)))
    first = [c for c in answer if c.startswith("mesh_force.")][0]
    return dict(status=res.status, ms=st["ms_per_step"], newton=st["newton_iterations"] / steps,
                jac=st["jacobians"], gmf_n=answer[first][1], answer=answer)


def largest_difference(a: dict, b: dict) -> float:
    """Largest relative difference of the means and GMF amplitudes of two runs' channels, each relative to its
    own value but at least 1e-3 of the largest of its kind (a line near zero does not dominate) [-]."""
    out = 0.0
    for k in (0, 1):
        ref = np.array([b[c][k] for c in b])
        val = np.array([a[c][k] for c in b])
        scale = np.maximum(np.abs(ref), 1e-3 * np.abs(ref).max())
        out = max(out, float(np.max(np.abs(val - ref) / scale)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", default="full", choices=("test", "coarse", "full"))
    ap.add_argument("--t-end", type=float, default=0.3, help="simulated time of the linear runs [s]")
    ap.add_argument("--nonlinear-t-end", type=float, default=0.25, help="simulated time of the nonlinear runs [s]")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--rules", default="0.5,0.2,0.1,every",
                    help="comma-separated: contractivities and/or 'every' (default: 0.5,0.2,0.1,every)")
    ap.add_argument("--formulations", default="linear,nonlinear")
    ap.add_argument("--rtols", default=None, help="comma-separated relative Newton tolerances (default: SolverSettings')")
    ap.add_argument("--nodes", default="lie-group,euler-parameters",
                    help="the nonlinear formulation's shaft-node rotation coordinates, comma-separated")
    args = ap.parse_args(argv)
    rules = args.rules.split(",")
    rtols = [None] if args.rtols is None else [float(v) for v in args.rtols.split(",")]
    forms = args.formulations.split(",")
    mod = load_scenario("baseline")
    gb, sc = mod.gearbox(args.level), mod.scenario(args.level)
    ramp = sc.torque_ramp_s
    sc_of = {"linear": sc.with_(t_end=args.t_end, steady_start=ramp + 0.5 * (args.t_end - ramp)),
             "nonlinear": sc.with_(t_end=args.nonlinear_t_end, steady_start=ramp + 0.5 * (args.nonlinear_t_end - ramp))}
    print("before:", uptime())
    for f in forms:                                   # warm-up: numba kernels
        Simulation(gb, sc.with_(t_end=0.005, steady_start=None), formulation=f, quiet=True).run()
    rows = []
    kinds = [(f, n) for f in forms for n in (args.nodes.split(",") if f == "nonlinear" else [None])]
    cases = [(f, n, rule, rtol) for f, n in kinds for rtol in rtols for rule in rules]
    for _ in range(args.rounds):
        for f, n, rule, rtol in cases:
            r = one_run(f, gb, sc_of[f], rule, rtol, n)
            rows.append(((f, n, rule, rtol), r))
            base = next(rr for c, rr in rows if c[0] == f)       # the formulation's first case of the first round
            print(f"{f:9s} {n or '':16s} {rule:6s} rtol {rtol or sc.solver.newton_rtol:.0e} {r['status']:6s} {r['newton']:5.2f} "
                  f"Newton/step  {r['jac']:6d} Jacobians  {r['ms']:7.3f} ms/step  GMF force {r['gmf_n']:.8g} N  "
                  f"channels vs first case ≤ {largest_difference(r['answer'], base['answer']):.1e}", flush=True)
    print("after:", uptime())
    for case in cases:
        sel = [r for c, r in rows if c == case]
        f, n, rule, rtol = case
        print(f"median {f:9s} {n or '':16s} {rule:6s} rtol {rtol or sc.solver.newton_rtol:.0e} "
              f"{statistics.median(r['newton'] for r in sel):5.2f} Newton/step "
              f"{statistics.median(r['ms'] for r in sel):7.3f} ms/step")


if __name__ == "__main__":
    main()
