"""Benchmark: Newton iterations per step against the Jacobian update rule, both formulations, interleaved.

Runs the seed 002/003 gearbox (default: the seed's fidelity, rigid housing) with Exudyn's modified Newton and
each update rule in turn — the Jacobian recomputed when an iteration contracts the residual by less than
``newton_contractivity`` (0.5 is Exudyn's default), or at every step — and prints per run iterations per step,
Jacobians, ms per step and the steady GMF amplitude of the mesh force of the first half (the answer must not move
with the rule). Rounds repeat the whole list (A B C … A B C …); ``uptime`` before and after.

Usage::

    python validation/perf/newton_updates.py [--level full] [--t-end 0.3] [--nonlinear-t-end 0.25] [--rounds 2]
                                             [--rules 0.5,0.2,0.1,every] [--formulations linear,nonlinear]
"""

from __future__ import annotations

import argparse
import statistics

from bench import uptime  # noqa: E402  (validation/perf/bench.py, beside this script)
from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.simulation import Simulation



def rule_settings(rule: str) -> dict:
    """SolverSettings changes of a rule: a contractivity (e.g. '0.2') or 'every' (a Jacobian at every step)."""
    return dict(jacobian_every_step=True) if rule == "every" else dict(newton_contractivity=float(rule))


def one_run(formulation, gb, sc, rule):
    sim = Simulation(gb, sc.with_(solver=sc.solver.with_(**rule_settings(rule))), formulation=formulation,
                     quiet=True)
    res = sim.run()
    st = res.stats
    steps = max(st["steps"], 1)
    ch = [c for c in res.channels if c.startswith("mesh_force.")][0]
    steady = res.time >= sc.steady_start
    gmf = res.info.mesh_frequency_hz
    amp = abs(line_component(res.time[steady], res.channels[ch][steady], gmf))
    return dict(status=res.status, ms=st["ms_per_step"], newton=st["newton_iterations"] / steps,
                jac=st["jacobians"], gmf_n=amp)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", default="full", choices=("test", "coarse", "full"))
    ap.add_argument("--t-end", type=float, default=0.3, help="simulated time of the linear runs [s]")
    ap.add_argument("--nonlinear-t-end", type=float, default=0.25, help="simulated time of the nonlinear runs [s]")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--rules", default="0.5,0.2,0.1,every",
                    help="comma-separated: contractivities and/or 'every' (default: 0.5,0.2,0.1,every)")
    ap.add_argument("--formulations", default="linear,nonlinear")
    args = ap.parse_args(argv)
    rules = args.rules.split(",")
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
    for _ in range(args.rounds):
        for f in forms:
            for rule in rules:
                r = one_run(f, gb, sc_of[f], rule)
                rows.append((f, rule, r))
                print(f"{f:9s} {rule:6s} {r['status']:6s} {r['newton']:5.2f} Newton/step  {r['jac']:6d} Jacobians  "
                      f"{r['ms']:7.3f} ms/step  GMF force {r['gmf_n']:.6g} N", flush=True)
    print("after:", uptime())
    for f in forms:
        for rule in rules:
            sel = [r for ff, rr, r in rows if ff == f and rr == rule]
            print(f"median {f:9s} {rule:6s} {statistics.median(r['newton'] for r in sel):5.2f} Newton/step "
                  f"{statistics.median(r['ms'] for r in sel):7.3f} ms/step")


if __name__ == "__main__":
    main()
