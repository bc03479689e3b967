"""Seed 001 study outputs: spectra lines and symmetry of the lumped power-split model."""

import pytest

from gearbox_mbs.reduced.power_split import simulate
from gearbox_mbs.post.signal import amplitude_spectrum
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed
from models.studies import power_split_study as study


@pytest.fixture(scope="module")
def ideal():
    model = seed.lumped_model()
    res = study.run_case(model, t_settle=0.01, n_mesh_cycles=16, steps_per_mesh=64)
    return model, res, study.metrics(res, model)


def test_ideal_train_dte_lines_are_mesh_harmonics(ideal):
    _, _, m = ideal
    for (p, h), d in m["dte"].items():
        # perfect gears: the only excitation is the mesh stiffness, so every line is a GMF harmonic
        assert d["dominant"][0] == (1600.0, "1xGMF") or d["dominant"][0][1] in ("1xGMF", "2xGMF")


def test_point_symmetry_cancels_the_radial_forces_on_the_input_gear(ideal):
    _, _, m = ideal
    # the two meshes of G3 are diametrically opposite and in phase (32 teeth, even): their forces on G3
    # form a pure couple at every instant, so G3's centre stays on its axis (1 pm of a 3 µm scale)
    for h in ("L", "R"):
        assert m["centre"][("G3", h)]["max_radial"] < 1e-12
        assert m["bearing"][("G3", h)]["radial_mean"] < 1e-3
    # and the paths are identical: G1 and G5 bearing loads are equal
    assert m["bearing"][("G1", "L")]["radial_mean"] == pytest.approx(m["bearing"][("G5", "L")]["radial_mean"], rel=1e-9)


@pytest.mark.slow      # ≈ 2 s: outside the default suite's budget, run in CI's selection
def test_eccentric_output_gear_shows_in_the_dte_at_its_shaft_speed():
    # 2 µm eccentricity on G1 only. The train follows it almost kinematically (soft output shaft, free
    # input torque): the transverse DTE of G1-G2 carries a line at the G1 shaft speed 1600/105 Hz whose
    # amplitude is the eccentricity's projection on the line of action, i.e. e itself
    e = 2e-6
    model = seed.lumped_model(eccentricity={"G1": (e, 0.0)})
    fm = model.mesh_frequency_hz()
    res = simulate(model, 0.03 + 320 / fm, 32, record_from=0.03)
    fs = 1.0 / (res.time[1] - res.time[0])
    f1 = 1600.0 / 105
    line = amplitude_spectrum(res["dte.G1-G2.L"], fs).amplitude_at(f1)
    assert line.frequency_hz == pytest.approx(f1, abs=0.2)  # refined between bins (5 Hz spacing)
    # 5 %: the elastic part (mesh and bearings against the load-shaft spring) is small
    assert line.amplitude == pytest.approx(e, rel=0.05)
