"""Seed 001 five-gear power split on the Exudyn core: meshes driven clockwise (the idlers G2, G4) and two
load shafts. Static identities: drive torque = output torque × z3/z1, mesh forces = torque / (r_b cos β_b)."""

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.simulation import Simulation


@pytest.mark.slow
def test_power_split_static_balance():
    from gearbox_mbs.catalog.gearboxes import seed001_power_split as s1

    gb = s1.gearbox(n_elements=6, slices_per_half=4, stiffness_shape="mean").with_(load_shaft=("G1", "G5"),
                                                                                    load_z=None)
    T = 10444.0                        # both outputs together (seed input 3183 N·m × 105/32)
    sc = Scenario(speed_rpm=600.0, torque=T, torque_ramp_s=0.02, t_end=0.5, steady_start=0.45,
                  solver=SolverSettings(compiled=False))
    res = Simulation(gb, sc, quiet=True).run()
    assert res.ok
    # power balance without friction (0.5 %: slow modes of the large idlers still ring in the window)
    assert res.mean("torque.G3") == pytest.approx(T * 32 / 105, rel=5e-3)
    gear_torque = {"G2-G3": T / 2 * 197 / 105, "G3-G4": T / 2 * 197 / 105, "G1-G2": T / 2, "G4-G5": T / 2}
    for mesh in gb.meshes:
        g = pair_geometry(gb.gear_pair(mesh))
        F = 0.5 * (res.mean(f"mesh_force.{mesh.name}.L") + res.mean(f"mesh_force.{mesh.name}.R"))
        assert F == pytest.approx(gear_torque[mesh.name] / (2 * g.rb2 * np.cos(g.beta_b)), rel=0.01)
    assert res.mean("speed.G2") < 0 < res.mean("speed.G1")
