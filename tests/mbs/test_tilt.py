"""Axis tilt of one gear half with the floating output shaft (seed 002 arrangement).

Physics: the output shaft has no axial bearing stiffness, so at frequencies far below its axial mode the
net axial mesh force on it vanishes: F_L sin β_b = F_R sin β_b, i.e. the two halves stay equally loaded
and the gear shuttles axially instead. A uniform gap ḡ on the left half (the out-of-plane part of the
tilt, see gearbox_mbs.geometry.deviations) is taken up by the axial shift Δz = −ḡ / (2 n_z,L) that
closes it on the left and opens it on the right by the same amount (n_z,L = axial component of the left
half's tooth normal).
"""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed


def run(tilt_rad):
    # ζ = 0.1 damps the axial (shuttle) mode of the floating shaft (≈ 90 Hz) within the run
    gb = seed.gearbox(input_elements=8, output_elements=8, slices_per_half=4, friction=0.0, stiffness_shape="mean",
                      mesh_damping_ratio=0.1)
    devs = {"pinion-gear": (HalfDeviation(gear="gear", half="L", tilt_out_of_plane=tilt_rad),)} if tilt_rad else {}
    sc = Scenario(torque_ramp_s=0.03, t_end=0.14, steady_start=0.09, deviations=devs,
                  solver=SolverSettings(jacobian_every_step=True, compiled=False))
    sim = Simulation(gb, sc, quiet=True)
    model = sim.build()
    return model, sim.run()


@pytest.mark.slow      # ≈ 6 s under load: outside the default suite's budget, run in CI's selection
def test_static_tilt_is_taken_up_by_the_axial_shuttle():
    m0, r0 = run(0.0)
    m1, r1 = run(math.radians(0.03))          # the seed's 0.03°
    assert r0.ok and r1.ok
    for r in (r0, r1):
        # equal load sharing of the halves (0.5 %: the remaining difference drives the decaying axial shuttle)
        assert r.mean("mesh_force.pinion-gear.L") == pytest.approx(r.mean("mesh_force.pinion-gear.R"), rel=5e-3)
    hm = next(h for h in m1.half_meshes if h.half == "L")
    g_mean = float(np.mean(hm.law.gap(0.0, 0.0)[0]))
    assert abs(g_mean) > 1e-5                  # the deviation is real (≈ −89 µm for 0.03°)
    n_z = hm.law.geometry.normal[2]
    dz_expected = -g_mean / (2 * n_z)
    dz = r1.mean("centre.gear.L.z") - r0.mean("centre.gear.L.z")
    # 3 %: elastic coupling (shaft axial strain between the halves, tilts) besides the rigid shift
    assert dz == pytest.approx(dz_expected, rel=0.03)
    # the pinion is held axially by its fixed bearing: it does not shuttle (< 1 % of the gear's shift)
    assert abs(r1.mean("centre.pinion.L.z") - r0.mean("centre.pinion.L.z")) < 0.01 * abs(dz)


@pytest.mark.slow
def test_rotating_tilt_antiphase_halves_drive_the_axial_shuttle():
    """A lean of the left gear half turning with the gear (seed: 0.03°) makes the floating gear shuttle
    axially at the shaft frequency f2; the only axial force on the output shaft is the mesh thrust, so
    (F_L − F_R) sin β_b = m ẍ: the halves fluctuate in antiphase (the seed's 180°) with a difference set
    by the shuttle's inertia force, while their sum hardly fluctuates."""
    gb = seed.gearbox(input_elements=8, output_elements=8, slices_per_half=6, friction=0.0)
    dev = HalfDeviation(gear="gear", half="L", tilt_in_plane=math.radians(0.03), tilt_rotating=True)
    sc = Scenario(torque_ramp_s=0.05, t_end=0.52, steady_start=0.2, deviations={"pinion-gear": (dev,)},
                  solver=SolverSettings(compiled=False))
    sim = Simulation(gb, sc, quiet=True)
    model = sim.build()
    res = sim.run()
    assert res.ok
    f2 = model.mesh_frequency / 32
    t = res.time

    def comp(x):
        w = (t >= 0.2) & (t < 0.2 + 2 / f2 - 0.5e-4)              # two full shaft periods
        xx = x[w] - np.polyval(np.polyfit(t[w], x[w], 1), t[w])
        return 2 * np.mean(xx * np.exp(-2j * np.pi * f2 * t[w]))

    cL = comp(res["mesh_force.pinion-gear.L"])
    cR = comp(res["mesh_force.pinion-gear.R"])
    cz = comp(res["centre.gear.L.z"])
    dphase = (np.degrees(np.angle(cR) - np.angle(cL)) + 180) % 360 - 180
    assert abs(abs(dphase) - 180) < 15                  # antiphase
    assert abs(cL + cR) < 0.3 * abs(cL - cR)            # the difference dominates
    g = model.half_meshes[0].law.geometry
    sin_bb = abs(g.normal[2])
    m_out = model.info["mass"]["output"]
    # axial Newton's law of the (rigid-body) shuttle, 15 %: shaft elasticity and the bearing damping
    assert abs(cL - cR) * sin_bb == pytest.approx(m_out * (2 * np.pi * f2) ** 2 * abs(cz), rel=0.15)
