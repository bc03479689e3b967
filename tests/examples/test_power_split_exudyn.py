"""Seed 001 five-gear power split on the Exudyn core (gearbox_mbs/catalog/scenarios/power_split.py).

Default run: one 'test'-level simulation (7 beam elements per shaft, 6 slices, 0.08 s at 3000 r/min) shared
by the checks of the mesh frequency, the mean mesh force per half against geometry, the equal power of
the two paths, the bearing balance and the results-file contract. Slow: the rigid-shaft limit against
the lumped model, and the G3 → G2 stage against the lumped statics.
"""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import pair_geometry, static_forces

pytest.importorskip("exudyn")

PAIRS = ("G2-G3", "G3-G4", "G1-G2", "G4-G5")
GEARS = ("G1", "G2", "G3", "G4", "G5")


@pytest.fixture(scope="module")
def run():
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import power_split as sc

    res = Simulation(sc.gearbox("test"), sc.scenario("test"), quiet=True).run()
    assert res.ok, res.metadata.get("message")
    return res


def _static_force(pair: str) -> float:
    """T/(r_b cos β_b) per half from geometry alone (ISO 21771), for the equal split of the seed's torque."""
    from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed

    return static_forces(pair_geometry(seed.pairs()[pair]), seed.pinion_torques()[pair], n_halves=2)["F_n"]


def test_results_file_has_every_contract_channel(run, tmp_path):
    from gearbox_mbs.post.results import Results

    back = Results.load(run.save(tmp_path / "ps.npz"))
    need = []
    for p in PAIRS:
        for h in "LR":
            need += [f"mesh_force.{p}.{h}", f"dte.{p}.{h}"] + [f"mesh_force_{c}.{p}.{h}" for c in "xyz"]
    for g in GEARS:
        need += [f"speed.{g}"] + [f"bearing_force.{g}-{h}.{c}" for h in "LR" for c in "xyz"]
        need += [f"centre.{g}.{h}.{c}" for h in "LR" for c in "xy"]
    need += ["torque.G3", "torque.G1", "torque.G5"]
    missing = [k for k in need if k not in back.channels]
    assert not missing
    n = len(back.time)
    assert all(back[k].shape == (n,) and np.all(np.isfinite(back[k])) for k in need)


def test_mesh_frequency_is_1600_hz_in_the_exudyn_mesh_force(run):
    from gearbox_mbs.post.signal import amplitude_spectrum, find_peaks

    assert run.metadata["mesh_frequency_hz"] == pytest.approx(32 * 3000 / 60, rel=1e-12)
    sel = run.window()
    fs = 1.0 / float(run.time[1] - run.time[0])
    for p in PAIRS:
        spec = amplitude_spectrum(run[f"mesh_force.{p}.L"][sel], fs)
        top = max(find_peaks(spec, n_peaks=5, fmin_hz=500.0), key=lambda pk: pk.amplitude)
        # strongest line above the start-up residues; the window is 40 mesh periods (Δf = 40 Hz), the
        # refined peak must sit within a quarter bin of 1600 Hz
        assert top.frequency_hz == pytest.approx(1600.0, abs=0.25 * spec.df_hz)


def test_mean_mesh_force_per_half_equals_the_static_value_from_geometry(run):
    # closed form: F_n = T3 / (2 paths · 2 halves · r_b3 cos β_b), r_b3 = z3 m_n cos α_t / (2 cos β),
    # tan β_b = tan β cos α_t; the outer meshes carry T3/2 · z1/z3 on r_b1 = r_b3 · z1/z3: the same force
    beta, alpha_n, mn = math.radians(29.958), math.radians(20.0), 7e-3
    alpha_t = math.atan(math.tan(alpha_n) / math.cos(beta))
    beta_b = math.atan(math.tan(beta) * math.cos(alpha_t))
    rb3 = 32 * mn * math.cos(alpha_t) / (2 * math.cos(beta))
    f_static = 3183.0 / (4 * rb3 * math.cos(beta_b))
    assert f_static == pytest.approx(7560.9, abs=0.1)        # the value quoted in the validation note
    for p in PAIRS:
        assert _static_force(p) == pytest.approx(f_static, rel=1e-9)
        for h in "LR":
            # 1 %: the window mean still holds the ring-down of the drive controller and of the idlers'
            # ≈ 100 Hz lateral mode from the non-equilibrium start (measured −0.6 %…+0.3 %)
            assert run.mean(f"mesh_force.{p}.{h}") == pytest.approx(f_static, rel=0.01)


def test_the_two_power_paths_carry_equal_power(run):
    """Power through each G3 mesh, Σ_halves F r_b3 cos β_b Ω₃, against the other path and the input."""
    from models.studies.power_split_exudyn import metrics

    m = metrics(run)
    p1, p2 = m["path_power"]["G2-G3"], m["path_power"]["G3-G4"]
    # point-symmetric layout: the two paths are images of each other (the load shares are equal by
    # construction, but the mesh forces that carry the power come out of the dynamics); 1 % as asked
    assert p1 == pytest.approx(p2, rel=0.01)
    # no friction: input = Σ paths = Σ outputs within 1 % (drive-loop ring-down in the window)
    assert p1 + p2 == pytest.approx(m["power"]["input"], rel=0.01)
    assert -(m["power"]["G1"] + m["power"]["G5"]) == pytest.approx(m["power"]["input"], rel=0.01)


def test_bearing_forces_balance_the_mesh_forces_and_the_applied_loads(run):
    """Per gear (Newton, window means): Σ mesh forces on the gear − Σ bearing forces = m Δv/T; overall
    Σ bearing forces = 0 (the applied loads are pure torques about the shaft axes: no net force)."""
    from models.studies.power_split_exudyn import bearing_balance

    bal = bearing_balance(run, run.window())
    total = np.zeros(3)
    f_ref = _static_force("G2-G3")
    for g in GEARS:
        fb, fm, fi = (np.array(bal[g][k]) for k in ("bearings", "meshes", "inertia"))
        scale = max(np.linalg.norm(fm), f_ref)
        # 0.1 % of the mesh resultant (measured 0.02 %): m Δv/T uses the half-centre velocities for the whole shaft (its
        # bending modes move the shaft ends a little differently) — without it the idlers' ≈ 100 Hz
        # ring leaves 1.4 % on G2
        assert np.linalg.norm(fm - fb - fi) < 0.001 * scale
        total += fb
    assert np.linalg.norm(total) < 0.01 * f_ref
    # G3's two meshes are diametrically opposite and in phase: their forces form a couple, no bearing load
    assert np.hypot(*bal["G3"]["bearings"][:2]) < 1e-3 * f_ref


@pytest.mark.slow
def test_rigid_shaft_limit_agrees_with_the_lumped_model():
    """Exudyn (shafts E × 48, bearings at the half centres, mesh phases 0) vs the lumped model (groove × 48,
    mesh phases 0): means within 1 %; GMF amplitude of the mesh force of the outer meshes within 3 % and
    of the G3 meshes within 35 % (see validation/seed001_power_split.md: G3's 1.1 kHz torsional mode lies
    below 1600 Hz, and G3's torsional boundary differs — the Exudyn drive stub of 5.5e6 N·m/rad and
    controller vs a constant input torque — as does the core's time-varying mesh damping ∝ k(t))."""
    from models.studies.power_split_exudyn import rigid_limit_comparison

    out = rigid_limit_comparison("coarse")
    assert out["exudyn"].ok
    for (p, h), (mx, ml, ax, al) in out["rows"].items():
        print(f"{p} {h}: mean {mx:.1f} / {ml:.1f} N, GMF {ax:.1f} / {al:.1f} N (Exudyn / lumped)")
        assert mx == pytest.approx(ml, rel=0.01)
        band = 0.35 if "G3" in p else 0.03
        assert ax == pytest.approx(al, rel=band)


@pytest.mark.slow
def test_exudyn_stage_means_match_the_lumped_statics():
    from gearbox_mbs.reduced.power_split import static_solution
    from gearbox_mbs.inputs.scenario import Scenario
    from gearbox_mbs.inputs.solver import SolverSettings
    from gearbox_mbs.simulation import Simulation
    from validation.seed001_power_split_crosscheck import T_LOAD, exudyn_subtrain, lumped_subtrain

    sc = Scenario(name="xcheck", speed_rpm=3000.0, torque=T_LOAD, torque_ramp_s=0.03, t_end=0.15, steady_start=0.1,
                  solver=SolverSettings(jacobian_every_step=True))
    res = Simulation(exudyn_subtrain(n_elements=6, slices=6), sc, quiet=True).run()
    assert res.status == "ok"
    st = static_solution(lumped_subtrain())
    sel = res.time >= 0.1
    for h in ("L", "R"):
        # the mean over whole mesh periods of the steady state is the static force; 1 % covers the decay of
        # the 20 Hz drive-controller transient within the window
        assert np.mean(res[f"mesh_force.G2-G3.{h}"][sel]) == pytest.approx(st.mesh_force[("G2-G3", h)], rel=0.01)
    for b in ("G3-L", "G3-R", "G2-L", "G2-R"):
        fx, fy, _ = st.bearing_force[b]
        ex = math.hypot(np.mean(res[f"bearing_force.{b}.x"][sel]), np.mean(res[f"bearing_force.{b}.y"][sel]))
        assert ex == pytest.approx(math.hypot(fx, fy), rel=0.01)
