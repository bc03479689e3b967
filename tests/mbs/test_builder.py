"""Exudyn gearbox core (tiny models): static mesh-force identity, herringbone axial balance, bearing
balance, shaft frequencies vs Timoshenko theory, solver failure handling, results file and CLI."""

import json
import math

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.slices import HelixSlices
from gearbox_mbs.mbs.builder import load_centroid_table
from helpers import mean_mesh_and_bearing_forces
from gearbox_mbs.inputs.train import Shaft, ShaftSegment
from gearbox_mbs.post.results import Results
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed



@pytest.fixture(scope="module")
def static_run():
    """Constant (mean ISO) stiffness, no friction, no deviations: 8/8 elements, 4 slices, 0.1 s."""
    gb = seed.gearbox(input_elements=8, output_elements=8, slices_per_half=4, friction=0.0, stiffness_shape="mean")
    sc = Scenario(name="static", torque_ramp_s=0.03, t_end=0.1, steady_start=0.06,
                  solver=SolverSettings(jacobian_every_step=True, compiled=False))
    res = Simulation(gb, sc, quiet=True).run()
    return gb, sc, res


def test_mean_mesh_force_equals_torque_over_base_radius(static_run):
    gb, sc, res = static_run
    assert res.status == "ok"
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    F_expected = sc.torque / (2 * g.rb2 * math.cos(g.beta_b))       # per half, along the tooth normal
    for h in "LR":
        # 1 %: the window (0.06–0.1 s = 10 mesh periods) still holds a little of the ramp transient
        assert res.mean(f"mesh_force.pinion-gear.{h}") == pytest.approx(F_expected, rel=0.01)


def test_herringbone_axial_forces_cancel(static_run):
    gb, sc, res = static_run
    fzL = res.mean("mesh_force_z.pinion-gear.L")
    fzR = res.mean("mesh_force_z.pinion-gear.R")
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    # each half carries F_n sin β_b axially, with opposite signs on the two halves
    assert abs(fzL) == pytest.approx(res.mean("mesh_force.pinion-gear.L") * math.sin(g.beta_b), rel=1e-3)
    assert fzL * fzR < 0
    assert abs(fzL + fzR) < 1e-3 * abs(fzL)        # symmetric halves: residual thrust < 0.1 %


def test_bearing_forces_balance_mesh_forces(static_run):
    gb, sc, res = static_run
    mesh, out, inp, total = mean_mesh_and_bearing_forces(res)
    scale = np.linalg.norm(mesh)
    # the output shaft passes the mesh force (on the gear) to its bearings, the input shaft the reaction;
    # 0.1 % of the mesh force (mean inertia forces vanish in steady state)
    np.testing.assert_allclose(out[:2], mesh[:2], atol=1e-3 * scale)
    np.testing.assert_allclose(inp[:2], -mesh[:2], atol=1e-3 * scale)
    np.testing.assert_allclose(total, 0.0, atol=1e-3 * scale)      # no external force, only torques
    # floating bearings carry no axial force
    for b in ("input-floating", "output-a", "output-b"):
        assert np.all(res[f"bearing_force.{b}.z"] == 0.0)


def test_torque_ratio_and_speeds(static_run):
    gb, sc, res = static_run
    # drive torque = output torque × z1/z2 without friction (power balance), speeds in the tooth ratio
    assert res.mean("torque.input") == pytest.approx(sc.torque * 25 / 32, rel=0.01)
    # 0.5 %: the PD speed drive (20 Hz) is still recovering from the load ramp in the 40 ms window
    assert res.mean("speed.input") == pytest.approx(sc.omega, rel=5e-3)
    assert res.mean("speed.output") / res.mean("speed.input") == pytest.approx(-25 / 32, rel=1e-4)


def test_results_file_round_trip(static_run, tmp_path):
    gb, sc, res = static_run
    p = res.save(tmp_path / "r.npz")
    back = Results.load(p)
    assert back.status == "ok" and back.stats["steps"] == res.stats["steps"]
    assert set(back.channels) == set(res.channels)
    np.testing.assert_array_equal(back["mesh_force.pinion-gear.L"], res["mesh_force.pinion-gear.L"])
    for name in ("dte.pinion-gear.R", "bearing_force.input-fixed.z", "speed.output", "torque.input",
                 "centre.gear.L.x", "mesh_force_y.pinion-gear.L"):
        assert name in back.channels
    assert back.metadata["mesh_frequency_hz"] == pytest.approx(250.0)


PINNED = Shaft("s", (0.0, 0.0), (ShaftSegment(0.0, 1.75, 0.34),), n_elements=40)


@pytest.fixture(scope="module")
def pinned_bending():
    from gearbox_mbs.mbs.modal import shaft_frequencies

    f = shaft_frequencies(PINNED, supports=(0.0, 1.75), n_modes=10)
    bending = [v for v in f if np.sum(np.isclose(f, v, rtol=1e-6)) == 2]   # x/y degenerate pairs
    return np.unique(np.round(bending, 6))


@pytest.mark.parametrize("n", [1, 2, 3])
def test_pinned_shaft_bending_frequencies_match_timoshenko(n, pinned_bending):
    from gearbox_mbs.mbs.modal import timoshenko_pinned

    sh, bending = PINNED, pinned_bending
    # 1 %: linear beam elements converge O(h²); at 40 elements the error is ≈ 0.1 % (mode 1)
    assert bending[n - 1] == pytest.approx(timoshenko_pinned(sh, n), rel=0.01)


def test_free_shaft_bending_frequencies_match_timoshenko_theory():
    """Free–free shaft (the 'free shaft' check): Exudyn beams vs a converged independent Timoshenko
    solution (fine-mesh planar FE, itself checked against the closed-form pinned–pinned case)."""
    from gearbox_mbs.mbs.modal import shaft_frequencies, timoshenko_fe, timoshenko_pinned

    ref_pinned = timoshenko_fe(PINNED, 400, "pinned")
    for k in range(3):       # the reference reproduces Timoshenko's closed form (O(h²): 5e-5 at mode 3)
        assert ref_pinned[k] == pytest.approx(timoshenko_pinned(PINNED, k + 1), rel=1e-4)
    ref_free = timoshenko_fe(PINNED, 400, "free")
    f = shaft_frequencies(PINNED, supports=(), n_modes=12)
    bending = np.unique(np.round([v for v in f if np.sum(np.isclose(f, v, rtol=1e-6)) == 2], 6))
    # 1 %: 40 linear SE(3) elements; measured +0.04 %, +0.13 %, +0.25 % for modes 1–3
    np.testing.assert_allclose(bending[:3], ref_free, rtol=0.01)


def test_newton_failure_keeps_partial_results_marked_failed():
    gb = seed.gearbox(input_elements=4, output_elements=4, slices_per_half=2, friction=0.0, stiffness_shape="mean")
    # an impossible Newton budget: one iteration, no step reduction, tolerance far below round-off
    sc = Scenario(torque_ramp_s=0.01, t_end=0.01,
                  solver=SolverSettings(compiled=False, newton_rtol=1e-15, newton_max_iter=1, adaptive_step=False,
                                        modified_newton=False))
    res = Simulation(gb, sc, quiet=True).run()
    assert res.status == "failed"
    assert "time reached" in res.metadata["message"]
    assert res.time[-1] < sc.t_end


def test_coarse_time_step_warns():
    gb = seed.gearbox(input_elements=4, output_elements=4, slices_per_half=2)
    sim = Simulation(gb, Scenario(t_end=0.01), solver=SolverSettings(steps_per_mesh=10, compiled=False), quiet=True)
    from gearbox_mbs.mbs.solve import time_step

    model = sim.build()
    with pytest.warns(RuntimeWarning, match="steps per mesh period"):
        dt = time_step(model, sim.solver)
    assert dt == pytest.approx(1 / (250.0 * 10))


def test_cli_run_baseline(tmp_path, capsys):
    from gearbox_mbs.cli import main

    out = tmp_path / "b.npz"
    rc = main(["run", "baseline", "--level", "test", "--t-end", "0.01", "--out", str(out),
               "--json"])
    assert rc == 0
    obj = json.loads(capsys.readouterr().out.strip())
    assert obj["status"] == "ok" and obj["out"] == str(out) and out.exists()
    res = Results.load(out)
    assert res.time[-1] == pytest.approx(0.01)
    rc = main(["run", "baseline", "--t-end", "-1"])
    assert rc == 2


@pytest.mark.slow      # ≈ 2 s: run in CI's selection
def test_newmark_agrees_with_generalized_alpha(static_run):
    gb, sc, res = static_run
    nm = Simulation(gb, sc.with_(solver=sc.solver.with_(method="newmark")), quiet=True).run()
    assert nm.status == "ok"
    for h in "LR":
        # same steady mean force within 0.2 % (Newmark adds no numerical damping, so the ramp transient
        # decays only by the physical damping)
        assert nm.mean(f"mesh_force.pinion-gear.{h}") == pytest.approx(res.mean(f"mesh_force.pinion-gear.{h}"), rel=2e-3)


def test_single_helical_pair_thrust_goes_to_the_fixed_bearings():
    from gearbox_mbs.inputs.gears import HelicalGear
    from gearbox_mbs.inputs.train import GearOnShaft

    gb = seed.gearbox(6, 6, 4, friction=0.0, stiffness_shape="mean")
    kw = dict(normal_module=0.025, helix_angle=math.radians(26), face_width=0.3, material=seed.STEEL)
    p = HelicalGear(teeth=25, hand=1, **kw)
    g = HelicalGear(teeth=32, hand=-1, bore_diameter=0.52, **kw)
    gb = gb.with_(gears=(GearOnShaft("pinion", "input", p, 0.0), GearOnShaft("gear", "output", g, 0.0)))
    gb = gb.replace_item("bearings", "output-a", kind="fixed", axial_stiffness=1e9)
    sc = Scenario(torque_ramp_s=0.03, t_end=0.08, steady_start=0.055,
                  solver=SolverSettings(compiled=False, jacobian_every_step=True))
    res = Simulation(gb, sc, quiet=True).run()
    pg = pair_geometry(gb.gear_pair(gb.meshes[0]))
    Fn = res.mean("mesh_force.pinion-gear.L")
    assert Fn == pytest.approx(sc.torque / (pg.rb2 * math.cos(pg.beta_b)), rel=0.01)    # one helix carries all
    thrust = res.mean("mesh_force_z.pinion-gear.L")
    assert abs(thrust) == pytest.approx(Fn * math.sin(pg.beta_b), rel=1e-3)
    # the axial thrust on the gear leaves through the (now fixed) output bearing, the reaction through the
    # input's fixed bearing (0.1 %)
    assert res.mean("bearing_force.output-a.z") == pytest.approx(thrust, rel=1e-3)
    assert res.mean("bearing_force.input-fixed.z") == pytest.approx(-thrust, rel=1e-3)


def test_friction_loss_matches_ohlendorf_gear_loss_factor(static_run):
    """Tooth friction μ: the drive torque rises by the mesh power loss P_V/P = μ H_V, with Ohlendorf's gear
    loss factor H_V = π (u+1)/(z1 u cos β_b) (1 − ε_α + ε_1² + ε_2²) (ISO/TR 14179-2; uniform μ, load shared
    equally by the pairs in contact — the same assumptions as the slice friction model)."""
    gb0, sc, res0 = static_run
    mu = 0.15
    gb = seed.gearbox(input_elements=8, output_elements=8, slices_per_half=4, friction=mu, stiffness_shape="mean")
    res = Simulation(gb, sc, quiet=True).run()
    loss = 1.0 - res0.mean("torque.input") / res.mean("torque.input")      # same transient in both runs
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    u = 32 / 25
    e1, e2 = g.g_a / g.p_bt, g.g_f / g.p_bt
    H_V = math.pi * (u + 1) / (25 * u * math.cos(g.beta_b)) * (1 - g.eps_alpha + e1**2 + e2**2)
    # 10 %: the smoothed sign (5 mm … 0.5 mm near the pitch point) and the discrete slices
    assert loss == pytest.approx(mu * H_V, rel=0.10)


def test_load_centroid_of_equal_shares_is_the_mean_tooth_position():
    """'constant' single-pair shape: every pair in contact carries the same share, so the load-weighted contact
    position of a slice is the mean of the positions s_k = s_start + (frac(φ_j) + k) p_bt ≤ s_end of its teeth."""
    pair = seed.gearbox().gear_pair(seed.gearbox().meshes[0])
    geo = pair_geometry(pair)
    sl = HelixSlices(geo, 7, iso6336_stiffness(pair, geometry=geo).k_mean, 1, 0.0, "constant")
    s_start = -(np.sqrt((0.5 * geo.da2) ** 2 - geo.rb2**2) - 0.5 * geo.dw2 * np.sin(geo.alpha_wt))
    s_end = np.sqrt((0.5 * geo.da1) ** 2 - geo.rb1**2) - 0.5 * geo.dw1 * np.sin(geo.alpha_wt)
    n = 64
    tab = load_centroid_table(sl, s_start, geo.p_bt, n)
    pj = sl.slice_phase(np.arange(n) / n)
    for i in range(n):
        for j in range(7):
            s = s_start + (pj[i, j] % 1.0 + np.arange(4)) * geo.p_bt
            s = s[s <= s_end + 1e-12]
            assert tab[i, j] == pytest.approx(s.mean(), abs=1e-9)
