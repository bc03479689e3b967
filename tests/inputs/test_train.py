"""Train parameters and scenario: validation messages, node placement, ramps (no Exudyn runs)."""

import math

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.mbs.shaft import node_positions, section_properties
from gearbox_mbs.inputs.train import Bearing, Mesh, Shaft, ShaftSegment
from gearbox_mbs.inputs.scenario import Scenario, ramp, ramp_integral
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed


def test_bad_values_name_field_and_range():
    with pytest.raises(ParameterError, match="n_elements"):
        Shaft("s", (0, 0), (ShaftSegment(0, 1, 0.3),), n_elements=0)
    with pytest.raises(ParameterError, match="axial_stiffness"):
        Bearing("b", "s", 0.0, 1e9, kind="fixed")            # a fixed bearing needs axial stiffness
    with pytest.raises(ParameterError, match="segments\\[1\\].z_start"):
        Shaft("s", (0, 0), (ShaftSegment(0, 1, 0.3), ShaftSegment(1.1, 2, 0.3)))
    with pytest.raises(ParameterError, match="slices_per_half"):
        Mesh("m", "a", "b", slices_per_half=0)
    with pytest.raises(ParameterError, match="speed_rpm"):
        Scenario(speed_rpm=-1)
    with pytest.raises(ParameterError, match="method"):
        SolverSettings(method="euler")
    with pytest.raises(ParameterError, match="bearings\\[x\\].shaft"):
        gb = seed.gearbox(4, 4, 2)
        gb.with_(bearings=gb.bearings + (Bearing("x", "nope", 0.0, 1e9),))


def test_floating_and_self_aligning_bearings_drop_stiffness():
    b = Bearing("b", "s", 0.0, 1e9, axial_stiffness=5e8, tilt_stiffness=1e7, kind="floating", self_aligning=True)
    assert b.k_axial == 0.0 and b.k_tilt == 0.0
    b = Bearing("b", "s", 0.0, 1e9, axial_stiffness=5e8, tilt_stiffness=1e7, kind="fixed", self_aligning=False)
    assert b.k_axial == 5e8 and b.k_tilt == 1e7


def test_node_positions_hit_required_points_and_count():
    gb = seed.gearbox()
    for sh, n in zip(gb.shafts, (100, 106)):
        req = [-0.65, 0.65, -0.245, 0.245]
        z = node_positions(sh, req)
        assert len(z) == n + 1
        for r in req:
            assert np.min(np.abs(z - r)) < 1e-9
        assert np.all(np.diff(z) > 0)


def test_section_of_solid_circle():
    sh = Shaft("s", (0, 0), (ShaftSegment(0, 1, 0.4),))
    sp = section_properties(sh.segments[0], sh)
    nu = sh.material.poisson_ratio
    assert sp["kappa"] == pytest.approx(6 * (1 + nu) / (7 + 6 * nu))          # Cowper, solid circle
    assert sp["I"] == pytest.approx(math.pi * 0.4**4 / 64)
    assert sp["inertia"][0, 0] == pytest.approx(2 * sp["I"] * sh.material.density)   # polar = 2 I ρ


def test_ramp_integral_is_the_integral_of_the_ramp():
    for shape in ("cosine", "linear"):
        t = np.linspace(0, 0.5, 20001)
        r = np.array([ramp(x, 0.2, shape) for x in t])
        num = np.concatenate([[0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])
        ana = np.array([ramp_integral(x, 0.2, shape) for x in t])
        np.testing.assert_allclose(num, ana, atol=1e-8)


def test_seed_operating_point_gives_the_seed_frequencies():
    sc = Scenario(speed_rpm=seed.SPEED_RPM)
    f1 = sc.speed_rpm / 60
    assert 25 * f1 == pytest.approx(250.0)            # seed GMF
    assert f1 * 25 / 32 == pytest.approx(7.8125)       # seed output shaft "7.81 Hz"
