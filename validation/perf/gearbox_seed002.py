"""Speed of the Exudyn gearbox core on the seed 002 model (rigid housing) and the coarse-shaft check.

Runs the seed gearbox (shafts 100/106 beam elements, 20 slices per half, 40 steps per mesh period,
600 rpm, 560 kN·m ramped over 0.2 s) and the same gearbox with coarse shafts (20/21 elements), prints
ms/step (wall and CPU of this process — the machine is shared, so the CPU figure is the comparable
one), the total wall time and its extrapolation to the seed's 1.5 s, and validates the coarse shafts
against the full beams: shaft bending frequencies on the bearing supports (gear halves as rigid
bodies) and the steady-state mesh response (mean force, GMF amplitudes of force and DTE).

Usage::

    PYTHONPATH=. python validation/perf/gearbox_seed002.py [--t-end 1.5] [--levels full,coarse] [--json FILE]
"""

from __future__ import annotations

import argparse

import numpy as np

from gearbox_mbs.io import save_json_atomic
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from validation.perf.housing_gearbox import LEVELS, N_SEED, seed_run


def shaft_modes(n_in, n_out, n_modes=4):
    from gearbox_mbs.mbs.builder import _gear_half_mass
    from gearbox_mbs.mbs.modal import shaft_frequencies

    gb = seed.gearbox(input_elements=n_in, output_elements=n_out)
    out = {}
    for sh in gb.shafts:
        pm = []
        for g in gb.gears:
            if g.shaft == sh.name:
                for _, half, zc in g.halves:
                    m, jp, jd = _gear_half_mass(half, sh.segment_at(zc).outer_diameter)
                    pm.append((zc, m, jp, jd))
        sup = [b.z for b in gb.bearings if b.shaft == sh.name]
        f = shaft_frequencies(sh, supports=sup, n_modes=2 * n_modes, point_masses=pm)
        out[sh.name] = [float(v) for v in np.unique(np.round(f, 3))[:n_modes]]
    return out


def run_level(level, t_end, quiet):
    n_in, n_out = LEVELS[level]
    res, sc, total = seed_run(level, t_end, quiet)
    st = res.stats
    fm = res.metadata["mesh_frequency_hz"]
    ts = sc.steady_window_start
    F = res["mesh_force.pinion-gear.L"] + res["mesh_force.pinion-gear.R"]
    dte = 0.5 * (res["dte.pinion-gear.L"] + res["dte.pinion-gear.R"])
    return dict(level=level, elements=(n_in, n_out), status=res.status, steps=st["steps"],
                ms_per_step_wall=st["ms_per_step"], ms_per_step_cpu=st["cpu_ms_per_step"],
                newton_per_step=st["newton_iterations"] / max(st["steps"], 1), total_wall_s=total,
                extrapolated_1p5s_wall_s=st["ms_per_step"] * N_SEED / 1e3,
                extrapolated_1p5s_cpu_s=st["cpu_ms_per_step"] * N_SEED / 1e3,
                mean_force_L=res.mean("mesh_force.pinion-gear.L", ts), mean_force_R=res.mean("mesh_force.pinion-gear.R", ts),
                gmf_force=abs(line_component(res.time, F, fm, ts)), gmf_dte=abs(line_component(res.time, dte, fm, ts)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--levels", default="full,coarse")
    ap.add_argument("--json", default=None)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    out = {"runs": [], "modes": {}}
    for lev in a.levels.split(","):
        r = run_level(lev, a.t_end, a.quiet)
        out["runs"].append(r)
        print(f"{lev:6s} {r['elements']} {r['status']}: {r['steps']} steps, {r['ms_per_step_wall']:.2f} ms/step wall, "
              f"{r['ms_per_step_cpu']:.2f} ms/step CPU, {r['newton_per_step']:.2f} Newton it./step, total "
              f"{r['total_wall_s']:.1f} s; 1.5 s ⇒ {r['extrapolated_1p5s_wall_s']:.0f} s wall / "
              f"{r['extrapolated_1p5s_cpu_s']:.0f} s CPU; mean F L/R {r['mean_force_L'] / 1e3:.1f}/"
              f"{r['mean_force_R'] / 1e3:.1f} kN, GMF F {r['gmf_force']:.0f} N, GMF DTE {r['gmf_dte'] * 1e6:.3f} µm",
              flush=True)
    for lev in a.levels.split(","):
        out["modes"][lev] = shaft_modes(*LEVELS[lev])
        print(f"{lev:6s} shaft bending frequencies on the bearings [Hz]: {out['modes'][lev]}")
    if len(out["runs"]) == 2:
        f, c = out["runs"]
        for k in ("mean_force_L", "gmf_force", "gmf_dte"):
            print(f"coarse vs full {k}: {c[k] / f[k] - 1:+.2%}")
        for sh in out["modes"]["full"]:
            d = [cv / fv - 1 for cv, fv in zip(out["modes"]["coarse"][sh], out["modes"]["full"][sh])]
            print(f"coarse vs full {sh} shaft frequencies: " + ", ".join(f"{x:+.2%}" for x in d))
        print(f"speed ratio full/coarse (CPU): {f['ms_per_step_cpu'] / c['ms_per_step_cpu']:.2f}")
    if a.json:
        save_json_atomic(a.json, out)


if __name__ == "__main__":
    main()
