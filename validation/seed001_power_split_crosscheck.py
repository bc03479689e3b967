"""Exudyn core vs the lumped power-split model on the G3 → G2 stage (one mesh).

This was the first cross-check, written while the core did not yet take clockwise-driven meshes or two
load shafts; the whole train now runs on the core (gearbox_mbs/catalog/scenarios/power_split.py) and its rigid-shaft
comparison with the lumped model is :func:`models.studies.power_split_exudyn.rigid_limit_comparison`.
The single-stage check is kept because it isolates one mesh: G3 speed-controlled at 3000 r/min, G2
loaded with the torque of one power path (3183/2 · 197/32 = 9798 N·m). The shafts are made 40× stiffer
than steel (rigid-shaft limit; the material check stops at 1e13 Pa). ``seed.gearbox()`` now applies the
ISO low-load factor and the lumped-equivalent mesh damping per mesh, so the stage has the lumped model's
mesh stiffness; drive and load act at the shaft ends (``coupling='end'``).

Compared: steady-state means of the mesh force per half and of the radial bearing forces (both models must
give the static values of the same geometry), and the mesh-force fluctuation (which depends on the
boundary conditions: the core's speed controller vs the lumped constant input torque, a load torque vs a
load shaft to constant speed — reported, not expected to agree).

Run: ``python validation/seed001_power_split_crosscheck.py`` (about 2–4 min; prints a table).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from gearbox_mbs.inputs.material import Material
from gearbox_mbs.inputs.train import GearTrain
from gearbox_mbs.reduced.power_split import PowerSplitModel, simulate, static_solution
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed

T_LOAD = seed.INPUT_TORQUE / 2 * 197 / 32


def exudyn_subtrain(n_elements: int = 8, slices: int = 10, stiffness_factor: float = 40.0) -> GearTrain:
    full = seed.gearbox(n_elements=n_elements, slices_per_half=slices)
    stiff = Material(youngs_modulus=seed.STEEL.youngs_modulus * stiffness_factor, poisson_ratio=0.3,
                     density=seed.STEEL.density, name="stiff steel")
    keep = ("G2", "G3")
    return GearTrain(name="seed001-G3-G2", shafts=tuple(replace(s, material=stiff) for s in full.shafts if s.name in keep),
                     gears=tuple(g for g in full.gears if g.name in keep),
                     bearings=tuple(b for b in full.bearings if b.shaft in keep),
                     meshes=tuple(m for m in full.meshes if m.name == "G2-G3"),
                     drive_shaft="G3", load_shaft="G2", drive_z=full.drive_z, load_z=seed.SHAFT_HALF_LENGTH)


def lumped_subtrain() -> PowerSplitModel:
    full = seed.lumped_model()
    g3 = replace(full.gear("G3"), torque=seed.INPUT_TORQUE / 2)
    g2 = replace(full.gear("G2"), load_stiffness=seed.load_shaft_stiffness(), load_side="R")
    mesh = next(m for m in full.meshes if m.name == "G2-G3")
    return PowerSplitModel(gears=(g2, g3), meshes=(mesh,), input_gear="G3", input_speed_rpm=seed.INPUT_SPEED_RPM)


def run(t_end: float = 0.3, steady: float = 0.2) -> dict:
    from gearbox_mbs.simulation import Simulation

    sc = Scenario(name="xcheck", speed_rpm=seed.INPUT_SPEED_RPM, torque=T_LOAD, torque_ramp_s=0.05, t_end=t_end,
                  steady_start=steady, solver=SolverSettings(jacobian_every_step=True))
    t0 = time.perf_counter()
    ex = Simulation(exudyn_subtrain(), sc, quiet=True).run()
    wall_ex = time.perf_counter() - t0
    lm = lumped_subtrain()
    st = static_solution(lm)
    t0 = time.perf_counter()
    lr = simulate(lm, 0.03 + 64 / lm.mesh_frequency_hz(), 64, record_from=0.03)
    wall_l = time.perf_counter() - t0
    sel = ex.time >= steady
    rows = []
    for h in ("L", "R"):
        k = f"mesh_force.G2-G3.{h}"
        rows.append((k, st.mesh_force[("G2-G3", h)], float(np.mean(ex[k][sel])), float(np.mean(lr[k])),
                     float(np.ptp(ex[k][sel])), float(np.ptp(lr[k]))))
    for b in ("G3-L", "G3-R", "G2-L", "G2-R"):
        fx, fy, _ = st.bearing_force[b]
        ex_r = math.hypot(np.mean(ex[f"bearing_force.{b}.x"][sel]), np.mean(ex[f"bearing_force.{b}.y"][sel]))
        lm_r = math.hypot(np.mean(lr[f"bearing_force.{b}.x"]), np.mean(lr[f"bearing_force.{b}.y"]))
        rows.append((f"bearing radial {b}", math.hypot(fx, fy), ex_r, lm_r, float("nan"), float("nan")))
    return {"rows": rows, "status": ex.status, "wall_exudyn_s": wall_ex, "wall_lumped_s": wall_l,
            "steps_exudyn": ex.stats.get("steps"), "steps_lumped": lr.stats["steps"]}


if __name__ == "__main__":
    out = run()
    print(f"Exudyn: {out['status']}, {out['steps_exudyn']} steps, {out['wall_exudyn_s']:.1f} s; "
          f"lumped: {out['steps_lumped']} steps, {out['wall_lumped_s']:.1f} s")
    print("| quantity | static (lumped) [N] | Exudyn mean [N] | lumped mean [N] | Exudyn p-p [N] | lumped p-p [N] |")
    print("|---|---|---|---|---|---|")
    for r in out["rows"]:
        print(f"| {r[0]} | {r[1]:.0f} | {r[2]:.0f} | {r[3]:.0f} | {r[4]:.0f} | {r[5]:.0f} |")
