"""Tooth micro-geometry gaps: each modification against its defining formula (written out here, independent
of the code's layout), agreement with the lead/profile gaps of ``deviations.py``, validation errors, and the
ISO 1328-1 pitch draw (tolerances recomputed by hand from the standard's equations)."""

import math

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.deviations import HalfDeviation, profile_slope_gap, slice_gap
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.slices import HelixSlices
from gearbox_mbs.geometry.tooth_modifications import (FlankModification, iso1328_pitch_deviations,
                                                      iso1328_pitch_tolerances, pair_gap, profile_layout,
                                                      roll_lengths, symmetric_modifications)

C = 30e-6  # a typical relief amount [m]


@pytest.fixture(scope="module")
def geom(seed002_pair):
    return pair_geometry(seed002_pair)


def gap(geom, mods, u, zeta=0.0, pair=0, half="L"):
    return pair_gap(mods, geom, half, np.asarray(u, float), zeta, pair)


@pytest.mark.parametrize("shape, p", [("linear", 1), ("parabolic", 2)])
def test_long_tip_relief_of_both_gears(geom, shape, p):
    ea = geom.eps_alpha
    pin = [FlankModification("pinion", tip_relief=C, tip_relief_shape=shape)]
    # default start: the single-pair boundary u = 1 (pinion tip at u = ε_α)
    u = np.array([0.0, 0.5, 1.0, 0.5 * (1 + ea), ea])
    assert np.allclose(gap(geom, pin, u), [0, 0, 0, C * 0.5 ** p, C], atol=1e-15)
    wheel = [FlankModification("gear", tip_relief=C, tip_relief_shape=shape)]
    # the gear tip is at u = 0, its single-pair boundary at u = ε_α − 1
    u = np.array([0.0, 0.5 * (ea - 1), ea - 1, 1.0, ea])
    assert np.allclose(gap(geom, wheel, u), [C, C * 0.5 ** p, 0, 0, 0], atol=1e-15)


def test_root_relief_and_start_by_diameter_or_roll_angle(geom):
    lay = profile_layout(geom, "pinion")
    rho_s = 0.5 * (lay.rho_sap + lay.rho_single_root)
    d_s = 2.0 * math.hypot(geom.rb1, rho_s)
    by_d = [FlankModification("pinion", root_relief=C, root_relief_start_diameter=d_s)]
    by_xi = [FlankModification("pinion", root_relief=C, root_relief_start_roll_angle=rho_s / geom.rb1)]
    u = np.linspace(-0.05, geom.eps_alpha, 41)
    assert np.allclose(gap(geom, by_d, u), gap(geom, by_xi, u), atol=1e-15)
    rho1, _ = roll_lengths(geom, u)
    expected = C * np.maximum((rho1 - rho_s) / (lay.rho_sap - rho_s), 0.0)   # linear, C at the SAP (u = 0)
    assert np.allclose(gap(geom, by_d, u), expected, atol=1e-15)
    assert gap(geom, by_d, 0.0) == pytest.approx(C, abs=1e-15)


def test_profile_slope_matches_the_deviation_model(geom):
    """Per pair, f_Hα (u/ε_α − ½) for the pinion and −f_Hα (u/ε_α − ½) for the gear (deviations.py's
    definition); the slice-weighted mean of ``profile_slope_gap`` agrees where one pair is in the slice."""
    f = 12e-6
    ea = geom.eps_alpha
    u = np.linspace(0.0, ea, 15)
    assert np.allclose(gap(geom, [FlankModification("pinion", profile_slope=f)], u), f * (u / ea - 0.5), atol=1e-17)
    assert np.allclose(gap(geom, [FlankModification("gear", profile_slope=f)], u), -f * (u / ea - 0.5), atol=1e-17)
    sl = HelixSlices(geom, 1, 1e9, shape="constant", average=False)
    dev = HalfDeviation("pinion", "L", profile_slope=f)
    for phase in (0.45, 0.9):   # single-pair zone ε_α − 1 < u < 1: one pair, the means coincide
        g_dev, _ = profile_slope_gap(dev, sl, phase)
        assert g_dev[0] == pytest.approx(gap(geom, [FlankModification("pinion", profile_slope=f)], phase), abs=1e-18)


def test_profile_crowning(geom):
    ea = geom.eps_alpha
    g = gap(geom, [FlankModification("pinion", profile_crowning=C)], [0.0, 0.25 * ea, 0.5 * ea, ea])
    assert np.allclose(g, [C, C / 4, 0.0, C], atol=1e-16)


def test_lead_modifications_and_the_deviation_model(geom):
    b = geom.face_width
    zeta = np.linspace(-b / 2, b / 2, 9)
    m = FlankModification("gear", "L", lead_crowning=C, helix_slope=8e-6, end_relief=5e-6,
                          end_relief_length=b / 8, end_relief_shape="parabolic")
    e = np.maximum((np.abs(zeta) - 3 * b / 8) / (b / 8), 0.0)
    expected = C * (2 * zeta / b) ** 2 + 8e-6 * zeta / b + 5e-6 * e ** 2
    assert np.allclose(gap(geom, [m], 0.5, zeta), expected, atol=1e-16)
    # HalfDeviation.crowning/lead_slope are along the tooth normal: the same flank along the transverse line
    # of action is × 1/cos β_b (reused formula, one convention conversion)
    sl = HelixSlices(geom, 12, 1e9)
    dev = HalfDeviation("gear", "L", crowning=C, lead_slope=8e-6)
    g_dev = slice_gap([dev], "L", sl, 0.3, 0.0, 0.0)[0] / math.cos(geom.beta_b)
    mine = gap(geom, [FlankModification("gear", "L", lead_crowning=C / math.cos(geom.beta_b),
                                        helix_slope=8e-6 / math.cos(geom.beta_b))], 0.5, sl.zeta)
    assert np.allclose(g_dev, mine, atol=1e-16)


def test_pitch_deviation_follows_the_tooth_pair(geom):
    z1, z2 = geom.z1, geom.z2
    e1 = np.arange(z1) * 1e-6
    e2 = np.arange(z2) * 1e-7
    mods = [FlankModification("pinion", pitch_deviation=tuple(e1)), FlankModification("gear", pitch_deviation=tuple(e2))]
    for n in (0, 7, z1, z2 + 3, 1000):
        assert gap(geom, mods, 0.6, 0.0, n) == pytest.approx(e1[n % z1] + e2[n % z2], abs=1e-18)
    # only its own half
    assert gap(geom, [FlankModification("pinion", "R", tip_relief=C)], geom.eps_alpha, half="L") == 0.0


def test_symmetric_modifications_cover_every_flank():
    mods = symmetric_modifications(tip_relief=C)
    assert {(m.gear, m.half) for m in mods} == {("pinion", "L"), ("pinion", "R"), ("gear", "L"), ("gear", "R")}
    assert all(m.tip_relief == C for m in mods) and not mods[0].is_zero and FlankModification().is_zero


@pytest.mark.parametrize("kw, field, text", [
    (dict(tip_relief=-1e-6), "tip_relief", "must be in [0, 0.001] m"),
    (dict(tip_relief=C, tip_relief_start_diameter=0.7, tip_relief_start_roll_angle=0.5),
     "tip_relief_start_roll_angle", "not both"),
    (dict(end_relief=5e-6), "end_relief_length", "must be > 0 m"),
    (dict(lead_crowning=0.01), "lead_crowning", "must be in [-0.001, 0.001] m"),
    (dict(tip_relief_shape="cubic"), "tip_relief_shape", "must be one of"),
    (dict(gear="ring"), "gear", "must be one of"),
    (dict(pitch_deviation=(0.0, "x")), "pitch_deviation[1]", "must be a number"),
])
def test_bad_values_name_the_field(kw, field, text):
    with pytest.raises(ParameterError) as e:
        FlankModification(**kw)
    assert e.value.field == field and text in str(e.value)


def test_geometry_dependent_checks(geom):
    lay = profile_layout(geom, "pinion")
    d_tip = 2 * math.hypot(geom.rb1, lay.rho_tip)
    with pytest.raises(ParameterError, match="tip_relief_start_diameter .* must lie on the active profile of the pinion"):
        gap(geom, [FlankModification("pinion", tip_relief=C, tip_relief_start_diameter=1.01 * d_tip)], 1.0)
    with pytest.raises(ParameterError, match="one deviation per tooth of the gear \\(32\\)"):
        gap(geom, [FlankModification("gear", pitch_deviation=(1e-6,) * 25)], 1.0)


def test_iso1328_tolerances_by_hand():
    # ISO 1328-1:2013 eq. (5), (6), d = 100 mm, m_n = 2 mm: A = 5 → f_pT = 0.1 + 0.8 + 5 = 5.9 µm,
    # F_pT = 0.2 + 5.5 + 1.4 + 12 = 19.1 → 19 µm; A = 7: × 2 → 11.8 → 12 µm and 38.2 → 38 µm
    t5 = iso1328_pitch_tolerances(0.100, 0.002, 5)
    t7 = iso1328_pitch_tolerances(0.100, 0.002, 7)
    assert t5["f_pT"] == pytest.approx(5.9e-6, abs=1e-12) and t5["F_pT"] == pytest.approx(19e-6, abs=1e-12)
    assert t7["f_pT"] == pytest.approx(12e-6, abs=1e-12) and t7["F_pT"] == pytest.approx(38e-6, abs=1e-12)
    with pytest.raises(ParameterError, match="grade"):
        iso1328_pitch_tolerances(0.1, 0.002, 12)


def test_iso1328_draw_stays_in_class_and_is_reproducible(geom):
    dev, info = iso1328_pitch_deviations(geom, "gear", 6, seed=42)
    e = np.asarray(dev) / math.cos(geom.alpha_t)                 # back to arcs on the reference circle
    f_pt = np.diff(np.r_[e, e[0]])                              # single pitches, closing round the gear
    assert len(dev) == geom.z2 and abs(f_pt.sum()) < 1e-18
    assert np.abs(f_pt).max() <= info["f_pT"] * (1 + 1e-12)
    assert np.ptp(e) <= info["F_pT"] * (1 + 1e-12)
    assert abs(np.mean(dev)) < 1e-18 and info["seed"] == 42 and info["grade"] == 6
    assert iso1328_pitch_deviations(geom, "gear", 6, seed=42)[0] == dev
    assert iso1328_pitch_deviations(geom, "gear", 6, seed=43)[0] != dev
