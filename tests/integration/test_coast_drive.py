"""Coast / overrun operation of the Exudyn core (scenario torque < 0: the output shaft pushes, the drive's speed
controller brakes): the meshes close their backlash and carry the load on the back flanks.

Physics checked on the seed 002 herringbone gearbox (tiny model: 8/8 shaft elements, 4 slices per half, mean ISO
stiffness, no friction): the static identity |F| = T / (2 r_b2 cos β_b) per half with the force along the back
normal n_b, the herringbone thrust balance, the bearing balance and the drive torque z1/z2 T (now braking); and
the run-out of an eccentric gear, which the DTE follows with amplitude e at the gear's shaft frequency on the
back flank exactly as on the drive flank, at the phase of the back-flank gap (−g_back / cos β_b; the drive
flank: +g / cos β_b). The old back-flank rule g_back = −g would put that line 2 α_wt ≈ 0.77 rad off.
"""

import math

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from helpers import mean_mesh_and_bearing_forces

T = 560e3                  # seed 002 output torque [N·m]


def _gearbox(friction=0.0):
    return seed.gearbox(input_elements=8, output_elements=8, slices_per_half=4, friction=friction,
                        stiffness_shape="mean")


@pytest.fixture(scope="module")
def coast_run():
    """Perfect gears, −560 kN·m over 0.03 s, 600 r/min, 0.1 s (Exudyn ≈ 1.5 s wall)."""
    pytest.importorskip("exudyn")
    from gearbox_mbs.simulation import Simulation

    gb = _gearbox()
    sc = Scenario(name="coast", torque=-T, torque_ramp_s=0.03, t_end=0.1, steady_start=0.06,
                  solver=SolverSettings(jacobian_every_step=True, compiled=False))
    sim = Simulation(gb, sc, quiet=True)
    res = sim.run()
    assert res.ok, res.metadata.get("message")
    return gb, sc, res, sim.model


def test_scenario_accepts_a_coast_torque_and_keeps_its_sign():
    sc = Scenario(torque=-1e5, torque_ramp_s=0.2)
    assert sc.load_torque(1.0) == -1e5 and sc.load_torque(0.1) == pytest.approx(-0.5e5)
    with pytest.raises(ValueError, match="torque"):
        Scenario(torque=-2e9)


def test_coast_with_friction_is_refused_naming_the_field():
    """Friction acts on the drive flank only; a coast run with μ > 0 would silently run frictionless."""
    pytest.importorskip("exudyn")
    from gearbox_mbs.mbs.builder import build_model

    with pytest.raises(ParameterError, match=r"friction.*drive flank only"):
        build_model(_gearbox(friction=0.15), Scenario(torque=-T, t_end=0.01))


def test_coast_force_per_half_is_the_torque_over_the_base_radius_on_the_back_flank(coast_run):
    gb, sc, res, model = coast_run
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    F_expected = T / (2 * g.rb2 * math.cos(g.beta_b))             # per half, along the tooth normal
    w = res.window()
    for hm in model.half_meshes:
        key = f"{hm.pair}.{hm.half}"
        F = res[f"mesh_force.{key}"][w]
        # back-flank force is negative by the channel convention; 1 %: the 10 mesh periods of the window still
        # hold a little of the ramp transient (measured −0.2 %, as in forward drive)
        assert F.mean() == pytest.approx(-F_expected, rel=0.01)
        assert np.all(F < 0) and np.all(res[f"contact_fraction.{key}"][w] == 0.0)   # never on the drive flank
        # the force of gear 1 on gear 2 lies along the back normal n_b (the channel is F n_b), not along the
        # drive normal (the transverse parts are 2 α_wt apart)
        vec = np.array([res[f"mesh_force_{a}.{key}"][w].mean() for a in "xyz"])
        nb, n = hm.law.geometry.normal_back, hm.law.geometry.normal
        np.testing.assert_allclose(vec, F.mean() * nb, rtol=1e-9, atol=1e-9 * F_expected)
        assert abs(vec @ n) < 0.8 * abs(vec @ nb)


def test_coast_thrust_of_the_halves_cancels(coast_run):
    gb, sc, res, _ = coast_run
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    fzL = res.mean("mesh_force_z.pinion-gear.L")
    fzR = res.mean("mesh_force_z.pinion-gear.R")
    assert abs(fzL) == pytest.approx(abs(res.mean("mesh_force.pinion-gear.L")) * math.sin(g.beta_b), rel=1e-3)
    assert fzL * fzR < 0
    assert abs(fzL + fzR) < 1e-3 * abs(fzL)        # symmetric halves: residual thrust < 0.1 % (measured 0.04 %)


def test_coast_bearing_forces_balance_and_the_drive_brakes(coast_run):
    gb, sc, res, _ = coast_run
    mesh, out, inp, total = mean_mesh_and_bearing_forces(res)
    scale = np.linalg.norm(mesh)
    # as in forward drive: 0.1 % of the mesh force (mean inertia forces vanish in steady state)
    np.testing.assert_allclose(out[:2], mesh[:2], atol=1e-3 * scale)
    np.testing.assert_allclose(inp[:2], -mesh[:2], atol=1e-3 * scale)
    np.testing.assert_allclose(total, 0.0, atol=1e-3 * scale)
    # the speed controller now absorbs the power: drive torque = z1/z2 × the (negative) load torque, 1 %
    assert res.mean("torque.input") == pytest.approx(-T * 25 / 32, rel=0.01)
    # the load torque pushes the output along its rotation (power in), the drive brakes (power out)
    assert res.mean("torque.output") * res.mean("speed.output") > 0
    assert res.mean("torque.input") * res.mean("speed.input") < 0
    assert res.mean("speed.output") / res.mean("speed.input") == pytest.approx(-25 / 32, rel=1e-4)


def _line(t, x, f):
    """Complex amplitude A e^{iφ} of A cos(2π f t + φ) by least squares with a constant and a drift [unit of x]."""
    A = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t), t - t.mean()])
    c = np.linalg.lstsq(A, x, rcond=None)[0]
    return complex(c[0], -c[1])


@pytest.mark.slow      # ≈ 8 s under load: outside the default suite's budget, run in CI's selection
@pytest.mark.parametrize("sense", ["drive", "coast"])
def test_eccentric_gear_run_out_is_followed_by_the_dte_on_either_flank(sense):
    """Output gear with 20 µm run-out on both halves (one physical offset), 300 r/min: its shaft line
    (3.906 Hz) lies far below the torsional modes, so the output (torque-loaded, free to turn) follows the gap
    quasi-statically and the DTE channel carries a line of amplitude e (measured 1.0003 e on both flanks).
    Its phase is that of the loaded flank's gap: +g / cos β_b on the drive flank, −g_back / cos β_b on the back
    flank (centres do not move: spin rows of both flanks are equal), the gaps taken from the gear's global
    offset E(θ) and the element's normals n, n_b at the shaft angles offset by the PD drive's static angle error
    −T_in / k_p (≈ ∓0.1 rad). Measured ≤ 0.006 rad apart (the input shaft's twist, ≈ T L / (G J_p) z1/z2
    ≈ 5e-3 rad, is not included); band 0.02 rad, while the old rule g_back = −g would be 2 α_wt = 0.77 rad off.
    Exudyn ≈ 6 s wall per case."""
    pytest.importorskip("exudyn")
    from gearbox_mbs.mbs.builder import gear_eccentricity_deviations
    from gearbox_mbs.simulation import Simulation

    e, rpm, psi0 = 20e-6, 300.0, 0.3
    gb = _gearbox()
    f2 = rpm / 60 * 25 / 32
    sc = Scenario(name=f"ecc-{sense}", speed_rpm=rpm, torque=T if sense == "drive" else -T, torque_ramp_s=0.05,
                  t_end=0.15 + 2 / f2, steady_start=0.15,
                  deviations=gear_eccentricity_deviations(gb, {"gear": (e, psi0)}),
                  solver=SolverSettings(compiled=False))
    sim = Simulation(gb, sc, quiet=True)
    res = sim.run()
    assert res.ok, res.metadata.get("message")
    model = sim.model
    w = res.window()
    t = res.time[w]
    dth = -res.mean("torque.input") / model.info["drive_kp"]      # static angle error of the PD drive [rad]
    r2 = model.ratios["output"]
    for hm in model.half_meshes:
        key = f"{hm.pair}.{hm.half}"
        law = hm.law
        n, nb = law.geometry.normal, law.geometry.normal_back
        cb = math.hypot(n[0], n[1])
        # the gear's global centre offset E(θ) (independent of deviations.py): the gear is body 2, so its drive
        # gap is +n·E and its back gap −n_b·E (both normals from the element geometry)
        th = np.array([law.nominal(tt)[1] for tt in t]) + r2 * dth
        E = e * np.column_stack([np.cos(th + psi0), np.sin(th + psi0), np.zeros_like(th)])
        g_drive, g_back = E @ n, -(E @ nb)
        ref = _line(t, g_drive / cb if sense == "drive" else -g_back / cb, f2)
        other = _line(t, -g_back / cb if sense == "drive" else g_drive / cb, f2)
        # the model's own gap function gives the same gaps (deviations.py against the global offset)
        gaps = np.array([law.gap(law.nominal(tt)[0] + dth, law.nominal(tt)[1] + r2 * dth) for tt in t])
        np.testing.assert_allclose(gaps[:, 0, 0], g_drive, rtol=0, atol=1e-15)
        np.testing.assert_allclose(gaps[:, 3, 0], g_back, rtol=0, atol=1e-15)
        z = _line(t, res[f"dte.{key}"][w], f2)
        assert abs(ref) == pytest.approx(e, rel=1e-6)             # the gap line: e cos β_b along n (or n_b)
        assert abs(z) == pytest.approx(e, rel=0.02), key           # 2 %: inertia M Ω² e and F/k parts ≪ 1 %
        assert abs(np.angle(z / ref)) < 0.02, key
        assert abs(np.angle(z / other)) > 0.5, key                # it really is the loaded flank's gap
        F = res[f"mesh_force.{key}"][w]
        assert np.all(F > 0) if sense == "drive" else np.all(F < 0)
