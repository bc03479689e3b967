"""Speed of the whole seed 002 gearbox with the flexible housing (target: 1.5 s simulated at 40 steps
per mesh period in ≤ 60 s wall on this 2-core machine).

For each shaft level (``coarse`` = 20/21 beam elements, the speed default; ``full`` = the seed's 100/106)
the gearbox runs with the rigid housing (bearings to ground: the in-run baseline), the coarse housing and
the full housing (both as the default fixed-base linear superelement), optionally also with the FFRF
housing for a short run. Prints ms/step (wall and CPU of this process — the machine is shared, so the CPU
figure is the comparable one), Newton iterations and Jacobians per step, the extrapolation to 1.5 s and
the ratios to the rigid housing; ``--measure`` runs one configuration over the whole 1.5 s.
``--elements tet4,tet10`` runs every flexible housing with each finite element (default tet4, the figures
below the issue-4 tables; tet10 is the prediction default of the gearbox since the element study in
validation/housing.md); ``--measure LEVEL:HOUSING[:ELEMENT]``.

Usage::

    PYTHONPATH=. python validation/perf/housing_gearbox.py [--t-end 0.2] [--levels coarse,full]
        [--housings rigid,coarse,full] [--elements tet4,tet10] [--ffrf-t-end 0.02] [--measure coarse:full:tet10]
        [--jacobian-every-step] [--json FILE]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gearbox_mbs.io import save_json_atomic
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline

LEVELS = {"full": (100, 106), "coarse": (20, 21)}
T_SEED = 1.5          # s simulated in the seed / the target
N_SEED = 15000        # steps for 1.5 s at 40 steps per 250 Hz mesh period


def seed_run(level, t_end, quiet, housing="rigid", formulation="linear", jacobian_every_step=False):
    """Build and run the seed 002 gearbox (shaft ``level``, 20 slices per half, the baseline scenario until
    ``t_end`` [s]) → (results, scenario, wall time of build + run [s]); shared with gearbox_seed002.py."""
    n_in, n_out = LEVELS[level]
    gb = seed.gearbox(input_elements=n_in, output_elements=n_out, slices_per_half=20)
    sc = baseline.scenario("full").with_(t_end=t_end, steady_start=min(0.3, 0.6 * t_end),
                                         solver=SolverSettings(jacobian_every_step=jacobian_every_step))
    sim = Simulation(gb, sc, housing=housing, quiet=quiet, housing_formulation=formulation)
    t0 = time.perf_counter()
    sim.build()
    res = sim.run()
    return res, sc, time.perf_counter() - t0


def run(level, housing, t_end, quiet, formulation="linear", housing_cache=None, jacobian_every_step=False,
        element="tet4"):
    """One gearbox run (flexible housing of finite ``element``); returns its figures (dict)."""
    n_in, n_out = LEVELS[level]
    h = housing
    t_load = 0.0
    if housing != "rigid":
        t0 = time.perf_counter()
        if housing_cache is not None and (housing, element) in housing_cache:
            h = housing_cache[(housing, element)]
        else:
            from gearbox_mbs.fem.housing import load_housing
            h = load_housing(housing, element=element)
            if housing_cache is not None:
                housing_cache[(housing, element)] = h
        t_load = time.perf_counter() - t0
    res, sc, total = seed_run(level, t_end, quiet, h, formulation, jacobian_every_step)
    st = res.stats
    fm = res.metadata["mesh_frequency_hz"]
    ts = sc.steady_window_start
    F = res["mesh_force.pinion-gear.L"] + res["mesh_force.pinion-gear.R"]
    acc = [k for k in res.channels if k.startswith("housing_acc.")]
    return dict(level=level, elements=(n_in, n_out), housing=housing, formulation=formulation if housing != "rigid" else "-",
                housing_element=element if housing != "rigid" else "-",
                housing_f1_hz=res.metadata.get("housing_f1_hz"),
                status=res.status, steps=st["steps"], t_end=t_end,
                ms_per_step_wall=st["ms_per_step"], ms_per_step_cpu=st["cpu_ms_per_step"],
                newton_per_step=st["newton_iterations"] / max(st["steps"], 1),
                jacobians_per_step=st["jacobians"] / max(st["steps"], 1),
                build_s=st.get("build_s", 0.0), housing_load_s=t_load, total_wall_s=total,
                extrapolated_1p5s_wall_s=st["ms_per_step"] * N_SEED / 1e3,
                extrapolated_1p5s_cpu_s=st["cpu_ms_per_step"] * N_SEED / 1e3,
                mean_force=res.mean("mesh_force.pinion-gear.L", ts) + res.mean("mesh_force.pinion-gear.R", ts),
                gmf_force=abs(line_component(res.time, F, fm, ts)),
                acc_rms_max=max((float(np.sqrt(np.mean(res[k][res.time >= ts] ** 2))) for k in acc), default=0.0))


def _line(r, base=None):
    s = (f"{r['level']:6s} housing {r['housing']:6s} {r['housing_element']:5s} {r['formulation']:6s} {r['status']}: "
         f"{r['steps']} steps, "
         f"{r['ms_per_step_wall']:.2f} ms/step wall, {r['ms_per_step_cpu']:.2f} CPU, "
         f"{r['newton_per_step']:.2f} Newton it./step, {r['jacobians_per_step']:.2f} Jac./step; run {r['total_wall_s']:.1f} s "
         f"(build {r['build_s']:.1f} s, housing load {r['housing_load_s']:.1f} s); 1.5 s ⇒ "
         f"{r['extrapolated_1p5s_wall_s']:.0f} s wall / {r['extrapolated_1p5s_cpu_s']:.0f} s CPU")
    if base is not None and r is not base:
        s += (f"; ratio to rigid: {r['ms_per_step_wall'] / base['ms_per_step_wall']:.2f} wall, "
              f"{r['ms_per_step_cpu'] / base['ms_per_step_cpu']:.2f} CPU")
    if r.get("housing_f1_hz"):
        s += f"; housing f1 {r['housing_f1_hz']:.1f} Hz"
    s += f"; mean F {r['mean_force'] / 1e3:.1f} kN, GMF F {r['gmf_force']:.0f} N, max rms housing acc {r['acc_rms_max']:.3g} m/s²"
    return s


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=0.2, help="simulated time per configuration [s]")
    ap.add_argument("--levels", default="coarse,full")
    ap.add_argument("--housings", default="rigid,coarse,full")
    ap.add_argument("--elements", default="tet4", help="finite elements of the flexible housings: tet4, tet10 or both")
    ap.add_argument("--ffrf-t-end", type=float, default=0.02,
                    help="simulated time of the FFRF comparison run (coarse shafts, coarse housing) [s]; 0: skip")
    ap.add_argument("--measure", default="",
                    help="LEVEL:HOUSING[:ELEMENT] run over the whole 1.5 s, e.g. coarse:coarse:tet10 (element default tet4)")
    ap.add_argument("--jacobian-every-step", action="store_true",
                    help="modified Newton with a new Jacobian at every step (default: only when Newton stalls)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    cache = {}
    out = {"runs": [], "t_end": a.t_end}
    # warm-up (numba kernel load, imports): not counted; 0.01 s so that the steady window (the last 40 %)
    # holds a whole mesh period for the GMF line (0.002 s raised in signal.line_component)
    run("coarse", "rigid", 0.01, True)
    jac = a.jacobian_every_step
    out["jacobian_every_step"] = jac
    for lev in filter(None, a.levels.split(",")):
        base = None
        for hs in a.housings.split(","):
            for el in (["tet4"] if hs == "rigid" else a.elements.split(",")):
                r = run(lev, hs, a.t_end, a.quiet, housing_cache=cache, jacobian_every_step=jac, element=el)
                base = r if hs == "rigid" else base
                out["runs"].append(r)
                print(_line(r, base), flush=True)
    if a.ffrf_t_end > 0:
        rr = run("coarse", "rigid", a.ffrf_t_end, a.quiet, jacobian_every_step=jac)
        rl = run("coarse", "coarse", a.ffrf_t_end, a.quiet, housing_cache=cache, jacobian_every_step=jac)
        rf = run("coarse", "coarse", a.ffrf_t_end, a.quiet, formulation="ffrf", housing_cache=cache,
                 jacobian_every_step=jac)
        out["ffrf"] = [rr, rl, rf]
        for r in (rr, rl, rf):
            print("short  " + _line(r, rr), flush=True)
        print(f"FFRF / linear (coarse housing, {a.ffrf_t_end:g} s): {rf['ms_per_step_cpu'] / rl['ms_per_step_cpu']:.1f}× CPU "
              f"per step")
    if a.measure:
        lev, hs, *el = a.measure.split(":")
        r = run(lev, hs, T_SEED, a.quiet, housing_cache=cache, jacobian_every_step=jac, element=(el or ["tet4"])[0])
        r["measured"] = True
        out["measured"] = r
        print(f"MEASURED 1.5 s: {_line(r)}; whole run incl. build {r['total_wall_s'] + r['housing_load_s']:.1f} s wall",
              flush=True)
    if a.json:
        save_json_atomic(a.json, out)


if __name__ == "__main__":
    main()
