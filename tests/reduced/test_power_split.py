"""Seed 001 power split, lumped translational–torsional model: physics checks."""

import math
from dataclasses import replace

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import frequencies, pair_geometry, static_forces
from gearbox_mbs.reduced.power_split import (HALVES, LumpedGear, PowerSplitModel, assemble, mesh_phases,
                                             simulate, static_solution)
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed

PAIRS = tuple(seed.PAIRS)


@pytest.fixture(scope="module")
def ideal():
    return seed.lumped_model()


@pytest.fixture(scope="module")
def ideal_run(ideal):
    """Steady state of the perfect train: 16 mesh cycles after 10 ms from the static solution."""
    fm = ideal.mesh_frequency_hz()
    return simulate(ideal, 0.01 + 16 / fm, 64, record_from=0.01)


def test_mesh_frequency_is_z3_n3_over_60(ideal, ideal_run):
    # f_m = 32 × 3000 / 60 = 1600 Hz exactly, for every mesh of the fixed-axis train
    for m in ideal.meshes:
        assert ideal.mesh_frequency_hz(m.name) == pytest.approx(1600.0, rel=1e-12)
    assert frequencies(pair_geometry(seed.pairs()["G2-G3"]), 3000.0)["mesh_frequency_hz"] == pytest.approx(1600.0)
    # the simulated mesh force repeats with the mesh period: its strongest line is at 1600 Hz
    f = ideal_run["mesh_force.G3-G4.L"]
    t = ideal_run.time
    spec = np.abs(np.fft.rfft(f - f.mean()))
    freq = np.fft.rfftfreq(f.size, t[1] - t[0])
    assert freq[np.argmax(spec)] == pytest.approx(1600.0, abs=0.5 / (t[-1] - t[0]))  # half a bin


def test_shaft_frequencies_follow_the_tooth_ratios(ideal):
    om = ideal.spin_speeds()
    f = {g: w / (2 * math.pi) for g, w in om.items()}
    assert f["G3"] == pytest.approx(50.0, rel=1e-12)
    assert f["G2"] == pytest.approx(50.0 * 32 / 197, rel=1e-12) and f["G4"] == pytest.approx(f["G2"], rel=1e-12)
    # the seed's "16 Hz = f_m / Z1" sideband is 1600/105 = 15.238 Hz, the G1/G5 shaft speed
    assert f["G1"] == pytest.approx(1600.0 / 105, rel=1e-12)


def test_static_solution_matches_geometry_per_half(ideal):
    st = static_solution(ideal)
    asm = assemble(ideal)
    geom = pair_geometry(seed.pairs()["G2-G3"])
    fn = static_forces(geom, seed.INPUT_TORQUE / 2, n_halves=2)["F_n"]  # T / (r_b cos β_b) per helix, per path
    for i, (p, h) in enumerate(asm.labels):
        # floating G3/G1/G5 balance the helices exactly: every half carries a quarter of the input torque
        assert st.mesh_force[(p, h)] == pytest.approx(fn, rel=1e-9)
        # mesh deflection = F / k_mean (the springs are linear)
        assert st.mesh_deflection[(p, h)] == pytest.approx(fn / asm.k_mean[i], rel=1e-9)
    # output shafts: torque = T_in/2 × 105/32, twist = T / k
    for g in ("G1", "G5"):
        assert st.load_torque[g] == pytest.approx(seed.INPUT_TORQUE / 2 * 105 / 32, rel=1e-9)
    # an output bearing carries the tangential and radial force of one helix: |F| = F_bt per helix
    f_bt = static_forces(geom, seed.INPUT_TORQUE / 2, n_halves=2)["F_bt"]
    fx, fy, _ = st.bearing_force["G1-L"]
    assert math.hypot(fx, fy) == pytest.approx(f_bt, rel=1e-9)


def test_dynamic_mean_mesh_force_equals_static_value(ideal, ideal_run):
    fst = {p: static_forces(pair_geometry(m.pair), seed.pinion_torques()[p], n_halves=2)["F_n"]
           for p, m in zip(PAIRS, ideal.meshes)}
    for p in PAIRS:
        for h in HALVES:
            f = ideal_run[f"mesh_force.{p}.{h}"]
            assert f.min() > 0.0  # no contact loss at this load: the backlash never opens
            # the time-varying stiffness shifts the mean only by a second-order term: 1 % of the static value
            assert f.mean() == pytest.approx(fst[p], rel=0.01)


def test_two_power_paths_carry_equal_power(ideal_run):
    p1 = np.mean(ideal_run["torque.G1"] * ideal_run["speed.G1"])
    p5 = np.mean(ideal_run["torque.G5"] * ideal_run["speed.G5"])
    p_in = np.mean(seed.INPUT_TORQUE * ideal_run["speed.G3"])
    # point symmetry about the G3 axis makes the two paths identical: equal to rounding (1 W of 500 kW)
    assert p1 == pytest.approx(p5, abs=1.0)
    # no losses in a periodic steady state but the damped vibration: 0.1 % of the input power
    assert p1 + p5 == pytest.approx(p_in, rel=1e-3)
    assert p_in == pytest.approx(seed.INPUT_TORQUE * 2 * math.pi * 50.0, rel=1e-4)


def test_mirror_layout_does_not_split_equally():
    # mirroring the layout reverses the rotation of the mirrored path: the two paths differ in compliance
    st = static_solution(seed.lumped_model(layout_kind="mirror"))
    t1, t5 = st.load_torque["G1"], st.load_torque["G5"]
    assert t1 + t5 == pytest.approx(seed.INPUT_TORQUE * 105 / 32, rel=1e-9)  # torque balance still holds
    assert abs(t1 - t5) > 0.01 * t1


def _balance(model, bearing_force, load_torque):
    """Resultant force and z-moment (about the G3 axis) on the whole train [N, N·m]."""
    asm = assemble(model)
    force = np.zeros(3)
    moment = 0.0
    for g in model.gears:
        for h in HALVES:
            b = np.asarray(bearing_force[f"{g.name}-{h}"])  # on the housing
            w = g.half_mass * np.array([*model.gravity, 0.0])
            f_on_train = -b + w
            force += f_on_train
            moment += g.position[0] * f_on_train[1] - g.position[1] * f_on_train[0]
        moment += g.spin_sign * g.torque
    for name, _, _, _ in asm.load_rows:
        moment -= model.gear(name).spin_sign * load_torque[name]
    return force, moment


def test_bearing_reactions_balance_the_applied_loads_static():
    # mirror layout with gravity: no symmetry helps; reactions + weights + torques must balance exactly
    model = seed.lumped_model(layout_kind="mirror", gravity=9.81)
    st = static_solution(model)
    force, moment = _balance(model, st.bearing_force, st.load_torque)
    total_weight = sum(2 * g.half_mass for g in model.gears) * 9.81
    assert np.all(np.abs(force) < 1e-9 * total_weight)
    assert abs(moment) < 1e-9 * seed.INPUT_TORQUE * 105 / 32


def test_bearing_reactions_balance_on_average_in_the_steady_state():
    model = seed.lumped_model(layout_kind="mirror", gravity=9.81)
    fm = model.mesh_frequency_hz()
    res = simulate(model, 0.01 + 8 / fm, 32, record_from=0.01)
    bf = {f"{g.name}-{h}": [res[f"bearing_force.{g.name}-{h}.{c}"].mean() for c in "xyz"]
          for g in model.gears for h in HALVES}
    lt = {g: res[f"torque.{g}"].mean() for g in ("G1", "G5")}
    force, moment = _balance(model, bf, lt)
    # the mean inertia force over whole mesh periods of a periodic response vanishes; what is left is the
    # decay of the start-up transient: 1 N against ~100 kN of weight and bearing load
    assert np.all(np.abs(force) < 1.0)
    assert abs(moment) < 1.0


def test_time_integration_settles_on_the_direct_static_solve():
    # constant stiffness, from rest at q = 0, strongly damped: the Newmark solution must come to rest on
    # the solution of K q = f (independent of the integrator: a direct linear solve)
    model = replace(seed.lumped_model(stiffness="constant", backlash=False, layout_kind="mirror", gravity=9.81),
                    load_damping_ratio=1.5, bearing_damping_ratio=0.7, mesh_damping_ratio=0.7,
                    groove_damping_ratio=0.7)
    asm = assemble(model)
    st = static_solution(asm)
    res = simulate(model, 0.12, 16, q0=np.zeros(asm.n_dof), record_from=0.11, asm=asm)
    for (p, h), d in st.mesh_deflection.items():
        # 1 nm of a 2–24 µm static mesh deflection
        assert res[f"mesh_deflection.{p}.{h}"][-1] == pytest.approx(d, abs=1e-9)
    for g in model.gears:
        for h in HALVES:
            i0 = asm.index[(g.name, h)]
            assert res[f"centre.{g.name}.{h}.y"][-1] == pytest.approx(st.q[i0 + 1], abs=1e-9)


def test_input_torque_on_one_end_loads_that_helix_more_when_located():
    # with G3 axially located its two helices cannot self-centre: the torsional wind-up of the groove
    # section between them leaves the far (right) helix with less load; floating G3 removes it
    located = static_solution(seed.lumped_model(located="all"))
    fl, fr = located.mesh_force[("G2-G3", "L")], located.mesh_force[("G2-G3", "R")]
    assert fl > fr * 1.01
    assert fl + fr == pytest.approx(2 * static_solution(seed.lumped_model()).mesh_force[("G2-G3", "L")], rel=1e-3)
    floating = static_solution(seed.lumped_model())
    assert floating.mesh_force[("G2-G3", "L")] == pytest.approx(floating.mesh_force[("G2-G3", "R")], rel=1e-9)


def test_mesh_phase_differences_are_invariant_under_layout_rotation(ideal):
    # rotating the whole layout about the G3 axis only changes where the input tooth sits: all mesh phases
    # shift by the same amount, their differences stay
    ph0 = mesh_phases(ideal)
    ang = 0.37
    c, s = math.cos(ang), math.sin(ang)
    gears = tuple(replace(g, position=(c * g.position[0] - s * g.position[1], s * g.position[0] + c * g.position[1]))
                  for g in ideal.gears)
    ph1 = mesh_phases(replace(ideal, gears=gears))
    d = [(ph1[k] - ph0[k]) % 1.0 for k in ph0]
    for x in d[1:]:
        assert min(abs(x - d[0]), 1 - abs(x - d[0])) < 1e-9
    # a rotation by one G3 tooth pitch changes nothing at all
    ang = 2 * math.pi / 32
    c, s = math.cos(ang), math.sin(ang)
    gears = tuple(replace(g, position=(c * g.position[0] - s * g.position[1], s * g.position[0] + c * g.position[1]))
                  for g in ideal.gears)
    ph2 = mesh_phases(replace(ideal, gears=gears))
    for k in ph0:
        assert min(abs(ph2[k] - ph0[k]), 1 - abs(ph2[k] - ph0[k])) < 1e-9


def test_bad_parameters_name_the_field(ideal):
    g = ideal.gears[0]
    with pytest.raises(ValueError, match="spin_sign"):
        LumpedGear(name="X", gear=g.gear, position=(0.0, 0.0), spin_sign=2)
    with pytest.raises(ValueError, match="position"):
        moved = tuple(replace(x, position=(x.position[0], x.position[1] - 1e-3)) if x.name == "G1" else x
                      for x in ideal.gears)
        PowerSplitModel(gears=moved, meshes=ideal.meshes, input_gear="G3", input_speed_rpm=3000.0)
    with pytest.raises(ValueError, match="layout"):
        seed.layout("triangle")


def test_gear_train_for_the_exudyn_core_matches_the_lumped_model(ideal):
    from gearbox_mbs.mbs.builder import shaft_ratios

    train = seed.gearbox()
    om = ideal.spin_speeds()
    ratios = shaft_ratios(train)  # the core's own graph walk over the meshes
    for g in ideal.gears:
        assert train.shaft(g.name).axis_xy == pytest.approx(g.position, abs=1e-12)
        assert ratios[g.name] == pytest.approx(g.spin_sign * om[g.name] / om["G3"], rel=1e-12)
    for m in train.meshes:
        assert train.gear_pair(m).center_distance == pytest.approx(
            pair_geometry(seed.pairs()[m.name]).center_distance, abs=1e-9)
    assert {b.name for b in train.bearings} == {f"{g}-{h}" for g in seed.TEETH_BORE for h in HALVES}


def test_backlash_dead_zone_and_back_flank_contact():
    from gearbox_mbs.reduced.power_split import _mesh_force

    geom = pair_geometry(seed.pairs()["G2-G3"])
    jbn = seed.BACKLASH * math.cos(geom.alpha_wt) * math.cos(geom.beta_b)  # normal backlash [m]
    asm = assemble(seed.lumped_model())
    assert asm.j_bn[0] == pytest.approx(jbn, rel=1e-12)
    k, c = 1e9, 1e3
    delta = np.array([1e-6, -1e-6, -0.5 * jbn, -jbn - 1e-6])
    f, state = _mesh_force(np.full(4, k), np.full(4, c), delta, np.zeros(4), np.full(4, jbn), True)
    # drive flank k δ; dead zone 0 over the whole backlash; back flank k (δ + j_bn) < 0
    assert f == pytest.approx([1e3, 0.0, 0.0, -1e3], abs=1e-9)
    assert list(state) == [1, 0, 0, -1]
    # damping acts only in contact
    f, _ = _mesh_force(np.full(4, k), np.full(4, c), delta, np.ones(4), np.full(4, jbn), True)
    assert f == pytest.approx([1e3 + c, 0.0, 0.0, -1e3 + c], abs=1e-9)


def test_light_load_and_run_out_open_the_mesh_without_force():
    # 200 N·m and 5 µm run-out on G3: the G3 meshes separate for part of each revolution; in the gap the
    # simulated mesh force is exactly zero and the contact iteration settles
    model = seed.lumped_model(input_torque=200.0, eccentricity={"G3": (5e-6, 0.0)}, stiffness="constant")
    res = simulate(model, 0.03, 32, record_from=0.005)
    assert res.status == "ok"
    d, f = res["mesh_deflection.G2-G3.L"], res["mesh_force.G2-G3.L"]
    gap = d < 0
    assert 0.02 < gap.mean() < 0.5
    assert np.all(f[gap] == 0.0)
    assert np.all(f[d > 2e-7] > 0.0)  # in firm contact the spring force exceeds any damping pull
