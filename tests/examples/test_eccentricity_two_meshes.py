"""Run-out of a gear shared by two meshes (seed 001 power split): every mesh of the gear must see the SAME
physical centre offset E(θ) = e (cos(θ + ψ₀), sin(θ + ψ₀), 0), rotating with the gear's global angle θ.

Analytic identity, per half-mesh of the built Exudyn model (no time integration): the drive-flank gap is
g = −n·E for the driving gear and g = +n·E for the driven one (n = the mesh's own 3-D tooth normal in the
global frame, i.e. cos β_b × the line-of-action unit vector · E), dg/dθ = ∓ n·(e_z × E), for the input
pinion G3 (two counter-clockwise meshes on opposite sides, lines of action antiparallel) and the idler G2
(driven in G2-G3, driving clockwise in G1-G2).
"""

import math

import numpy as np
import pytest

from gearbox_mbs.mbs.builder import build_model, gear_eccentricity_deviations
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed
from gearbox_mbs.catalog.scenarios import power_split as sc

E = 2e-6          # [m]


@pytest.fixture(scope="module")
def built():
    pytest.importorskip("exudyn")
    train = sc.gearbox("test", stiffness_shape="mean", slices_per_half=2)
    ecc = {"G3": (E, 0.4), "G2": (1.5 * E, -2.2)}
    devs = gear_eccentricity_deviations(train, ecc)
    model = build_model(train, sc.scenario("test").with_(deviations=devs), compiled=False)
    return train, ecc, devs, model


def test_mapping_covers_every_mesh_and_half_of_the_gear(built):
    train, ecc, devs, _ = built
    # G3 drives G2-G3 and G3-G4; G2 is driven in G2-G3 and drives G1-G2; nothing on G4-G5
    assert sorted(devs) == ["G1-G2", "G2-G3", "G3-G4"]
    roles = {m: sorted((d.gear, d.half) for d in v) for m, v in devs.items()}
    assert roles["G2-G3"] == [("gear", "L"), ("gear", "R"), ("pinion", "L"), ("pinion", "R")]
    assert roles["G3-G4"] == [("pinion", "L"), ("pinion", "R")]
    assert roles["G1-G2"] == [("pinion", "L"), ("pinion", "R")]
    # opposite centre lines of the two G3 meshes: phases differ by π
    p23 = {d.eccentricity_phase for d in devs["G2-G3"] if d.gear == "pinion"}
    p34 = {d.eccentricity_phase for d in devs["G3-G4"]}
    assert len(p23) == len(p34) == 1
    assert math.cos(p23.pop() - p34.pop()) == pytest.approx(-1.0, abs=1e-12)
    with pytest.raises(ValueError, match="G9"):
        gear_eccentricity_deviations(train, {"G9": (E, 0.0)})


def test_each_mesh_sees_the_same_global_offset(built):
    """g = ∓ n·E(θ_gear), dg/dθ = ∓ n·(e_z × E) for every half-mesh of G3 and G2, at arbitrary angles of both
    gears (the core takes the global counter-clockwise angle of each node). Tolerance 1e-15 m: the gaps are
    evaluated from the same cos/sin, ~1e-6 m."""
    train, ecc, _, model = built
    rng = np.random.default_rng(3)
    checked = set()
    for hm in model.half_meshes:
        mesh = next(m for m in train.meshes if m.name == hm.pair)
        law = hm.law
        if law.gap is None:
            assert mesh.pinion not in ecc and mesh.gear not in ecc
            continue
        n = law.geometry.normal
        for _ in range(5):
            th1, th2 = rng.uniform(-7.0, 7.0, 2)
            g, dg1, dg2 = law.gap(th1, th2)[:3]
            exp_g, exp_1, exp_2 = 0.0, 0.0, 0.0
            for name, th, sgn in ((mesh.pinion, th1, -1.0), (mesh.gear, th2, 1.0)):
                if name in ecc:
                    e, psi0 = ecc[name]
                    ev = e * np.array([math.cos(th + psi0), math.sin(th + psi0), 0.0])
                    dev = np.array([-ev[1], ev[0], 0.0])
                    exp_g += sgn * float(n @ ev)
                    if name == mesh.pinion:
                        exp_1 += sgn * float(n @ dev)
                    else:
                        exp_2 += sgn * float(n @ dev)
                    checked.add((name, hm.pair, hm.half))
            np.testing.assert_allclose(g, exp_g, rtol=0, atol=1e-15)
            np.testing.assert_allclose(dg1, exp_1, rtol=0, atol=1e-15)
            np.testing.assert_allclose(dg2, exp_2, rtol=0, atol=1e-15)
    assert len(checked) == 8      # G3 on 2 meshes × 2 halves, G2 on 2 meshes × 2 halves


def test_rigid_translation_of_the_pinion_cancels_its_run_out(built):
    """Physical meaning: translating G3's node by −E(θ) puts its teeth back where a perfect G3 would have them,
    so the rigid approach of both G3 meshes must cancel the gap exactly (B_u · (−E) − g = 0 on every slice),
    although the two lines of action are antiparallel. Tolerance 1e-15 m (rounding of ~1e-6 m terms)."""
    train, ecc, _, model = built
    e, psi0 = ecc["G3"]
    for th in (0.0, 1.3, -2.9):
        ev = e * np.array([math.cos(th + psi0), math.sin(th + psi0), 0.0])
        for hm in model.half_meshes:
            if hm.pair not in ("G2-G3", "G3-G4"):
                continue
            law = hm.law
            w = np.zeros(12)
            w[0:3] = -ev                    # G3 is gear 1 (driver) of both meshes
            g = law.gap(th, 0.0)[0]
            # the driven gear's (G2) run-out of G2-G3 is taken out with θ_G2 chosen where it vanishes on n
            if hm.pair == "G2-G3":
                e2, p2 = ecc["G2"]
                n = law.geometry.normal
                th2 = math.atan2(-n[0], n[1]) - p2     # E_G2 ⟂ n: no G2 contribution
                g = law.gap(th, th2)[0]
            np.testing.assert_allclose(law.B @ w - g, 0.0, rtol=0, atol=1e-15)


def test_lumped_model_uses_the_same_offset(built):
    """The lumped model's eccentricity term (e_a(t) − e_b(t))·n with e = e(cos(sΩt + ψ₀), sin(sΩt + ψ₀)) is
    the same physical offset: its contribution to δ on each G3 half-mesh equals −g of the core at θ = sΩt."""
    from gearbox_mbs.reduced.power_split import _ecc, assemble

    _, ecc, _, model = built
    lm = seed.lumped_model(eccentricity={"G3": ecc["G3"]})
    asm = assemble(lm, table_points=8)
    om3 = asm.omega["G3"]
    t = 0.0123
    e_l, _ = _ecc(asm, t)
    for i, (pair, half) in enumerate(asm.labels):
        if pair not in ("G2-G3", "G3-G4"):
            continue
        hm = next(h for h in model.half_meshes if h.pair == pair and h.half == half)
        # the lumped normal of a half is the core's (same driver → driven frame and drive sense)
        np.testing.assert_allclose(asm.normals[i], hm.law.geometry.normal, atol=1e-12)
        e2 = ecc["G2"]
        n = hm.law.geometry.normal
        th2 = math.atan2(-n[0], n[1]) - e2[1]
        g = hm.law.gap(om3 * t, th2)[0]
        np.testing.assert_allclose(e_l[i], -g, rtol=0, atol=1e-15)


@pytest.mark.slow        # Exudyn 0.3 s at the test level (≈ 50 s wall) + the lumped model (≈ 2 s)
def test_rigid_limit_runout_response_agrees_with_the_lumped_model():
    """2 µm run-out of G3, rigid-shaft limit of the Exudyn train (bearings at the half centres) against the
    lumped model with the same output boundary (torque loads): the 50 Hz lines of the G3 and outer mesh forces
    and of the G3 centre. Measured within 4 %; band 10 %: the Exudyn shafts are 48× steel, not rigid, G3 is
    speed-controlled through its stub (lumped: constant torque), the core's mesh damping follows k(t), and the
    lightly damped 61 Hz antiphase mode (idler paths counter-rotating, G3 translating along the line of
    action) still beats with the 50 Hz response by ±2 % in the lumped model over 0.4–1.5 s."""
    from models.studies.power_split_exudyn import runout_exudyn, runout_lumped

    ex = runout_exudyn("G3", E, 0.0, variant="rigid", level="test", t_end=0.3, window_s=0.1)
    lm = runout_lumped("G3", E, 0.0, rigid=True, loads="torques", n_slices=ex["slices"])
    for k in ("mesh_force.G2-G3.L", "mesh_force.G3-G4.L", "mesh_force.G1-G2.L"):
        assert ex["lines"][k][0] == pytest.approx(lm["lines"][k][0], rel=0.10), k
    c_ex = math.hypot(ex["lines"]["centre.G3.L.x"][0], ex["lines"]["centre.G3.L.y"][0])
    c_l = math.hypot(lm["lines"]["centre.G3.L.x"][0], lm["lines"]["centre.G3.L.y"][0])
    assert c_ex == pytest.approx(c_l, rel=0.10)
    # the two G3 meshes answer in antiphase (same offset, antiparallel lines of action)
    d = ex["lines"]["mesh_force.G2-G3.L"][1] - ex["lines"]["mesh_force.G3-G4.L"][1]
    assert math.cos(d) == pytest.approx(-1.0, abs=0.02)


@pytest.mark.slow        # Exudyn 0.8 s at 300 r/min, test level (≈ 12 s wall)
def test_quasi_static_runout_counter_rotates_the_idlers_and_leaves_g3_in_place():
    """Slow rotation (G3 at 300 r/min: shaft line 5 Hz, ten times below the ≈ 50 Hz antiphase mode of the
    steel model): the two G3 meshes see antiparallel gaps of amplitude e cos β_b, which the idler paths
    (torque-loaded) follow by counter-rotating. So the rigid approach of each G3 mesh follows its gap — the
    core's DTE channel (mean normal approach / cos β_b) carries a line of amplitude e, antiphase between the
    meshes — while G3 itself does not translate and the mesh forces do not change. Estimates: the inertia of a
    path (≈ 3.7 t on the line of action) needs M Ω² e ≈ 7 N; G3 moves by ≈ 2 M Ω² e / k_support ≈ 0.01 e."""
    from models.studies.power_split_exudyn import runout_exudyn

    r = runout_exudyn("G3", E, 0.0, variant="steel", level="test", t_end=0.8, window_s=0.4, speed_rpm=300.0)
    ln = r["lines"]
    assert ln["dte.G2-G3.L"][0] == pytest.approx(E, rel=0.03)       # F/k and G3 motion parts ≲ 1 %
    c = math.hypot(ln["centre.G3.L.x"][0], ln["centre.G3.L.y"][0])
    assert c < 0.05 * E
    for k in ("mesh_force.G2-G3.L", "mesh_force.G3-G4.L", "mesh_force.G1-G2.L"):
        assert ln[k][0] < 50.0, k                                    # of a 7.56 kN mean
    d = ln["mesh_force.G2-G3.L"][1] - ln["mesh_force.G3-G4.L"][1]
    assert math.cos(d) == pytest.approx(-1.0, abs=0.05)


def test_shaft_line_fit_and_its_window_errors():
    """The line fit returns A, φ of A cos(2πf t + φ) on a drifting signal over a non-integer number of periods
    (exact model: to rounding, 1e-9), and a window without a whole period or without samples is a ValueError
    naming the value and its bound (a t_start after the record raised IndexError)."""
    from models.studies.power_split_exudyn import shaft_line

    t = np.arange(1000) / 1000.0                   # [s], 1 kHz
    x = 2.0 * np.cos(2 * np.pi * 50.0 * t + 0.3) + 0.1 * t + 0.5
    amp, ph = shaft_line(t, x, 50.0, 0.2033)
    assert amp == pytest.approx(2.0, abs=1e-9) and ph == pytest.approx(0.3, abs=1e-9)
    with pytest.raises(ValueError, match=r"^f_hz = 1.0 is invalid: must be ≥ 1.25156 Hz"):
        shaft_line(t, x, 1.0, 0.2)                 # 0.799 s window: no whole 1 s period
    with pytest.raises(ValueError, match=r"^t_start = 2 is invalid: must leave at least 2 samples of the record"):
        shaft_line(t, x, 50.0, 2)
