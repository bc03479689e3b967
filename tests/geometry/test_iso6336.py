"""ISO 6336-1 method B against the published ISO/TR 6336-30 Example 1."""

import math

import pytest

from gearbox_mbs.geometry.iso6336 import basic_rack_factor, iso6336_stiffness, q_prime
from gearbox_mbs.inputs.gears import ISO53_RACKS, GearPair, HelicalGear, HerringboneGear


def iso_tr_6336_30_example1():
    """m_n = 8 mm, z = 17/103, β = 15.8°, b = 100 mm, a = 500 mm, x = 0.145/0, basic rack D."""
    ha, hf, rho = ISO53_RACKS["D"]
    kw = dict(normal_module=0.008, helix_angle=math.radians(15.8), face_width=0.100, addendum_coef=ha,
              dedendum_coef=hf, root_radius_coef=rho)
    return GearPair(HelicalGear(17, hand=1, profile_shift=0.145, **kw), HelicalGear(103, hand=-1, **kw),
                    center_distance=0.500)


def test_published_example():
    s = iso6336_stiffness(iso_tr_6336_30_example1(), torque=9000.0)
    # published values are given to 3 decimals from rounded intermediates (ε_α = 1.549): ±0.003 N/(mm·µm)
    assert s.C_B == pytest.approx(0.9, abs=1e-12)
    assert s.c_prime_th == pytest.approx(17.856, abs=0.003)
    assert s.c_prime == pytest.approx(12.370, abs=0.003)
    assert s.c_gamma_alpha == pytest.approx(17.465, abs=0.003)
    assert s.c_gamma_beta == pytest.approx(14.845, abs=0.003)
    assert s.load_factor == 1.0  # F_t/b = 1273 N/mm > 100 N/mm: no low-load correction


def test_low_load_correction_is_linear_below_100_N_per_mm():
    pair = iso_tr_6336_30_example1()
    d1_mm = 17 * 8 / math.cos(math.radians(15.8))
    t_50 = 50.0 * 100.0 * d1_mm / 2000.0  # torque giving F_t/b = 50 N/mm
    s = iso6336_stiffness(pair, torque=t_50)
    assert s.load_factor == pytest.approx(0.5, rel=1e-12)
    assert s.c_prime == pytest.approx(0.5 * iso6336_stiffness(pair).c_prime, rel=1e-12)


def test_internal_gear_uses_infinite_virtual_teeth():
    # the 1/z_n2 terms C3 and C7 vanish; x2 keeps its C6 and C9 terms
    assert q_prime(30.0, math.inf, 0.0, 0.5) == pytest.approx(
        0.04723 + 0.15551 / 30.0 - 0.00193 * 0.5 + 0.00182 * 0.25, rel=1e-14)


def test_basic_rack_factor():
    assert basic_rack_factor(1.2, math.radians(20)) == pytest.approx(1.0)
    assert basic_rack_factor(1.25, math.radians(20)) == pytest.approx(0.975)
    assert basic_rack_factor(1.25, math.radians(25)) == pytest.approx(0.975 * 1.1)


def test_herringbone_mean_stiffness_is_two_helices():
    kw = dict(normal_module=0.025, helix_angle=math.radians(26), face_width=0.24, gap_width=0.25)
    pair = GearPair(HerringboneGear(25, hand_left=1, **kw), HerringboneGear(32, hand_left=-1, **kw))
    s = iso6336_stiffness(pair)
    assert s.k_mean_transverse == pytest.approx(s.c_gamma_alpha * 240.0 * 1e6, rel=1e-14)  # N/(mm·µm)·mm → N/m
    # along the tooth normal: F_n = F_bt / cos β_b, δ_n = δ_t cos β_b → k_n = k_t / cos²β_b
    beta_b = math.asin(math.sin(math.radians(26)) * math.cos(math.radians(20)))
    assert s.k_mean == pytest.approx(s.k_mean_transverse / math.cos(beta_b) ** 2, rel=1e-14)
    assert s.k_mean_total == pytest.approx(2 * s.k_mean, rel=1e-14)
