"""Palmgren line-contact bearing stiffness: Stribeck's constant, the tangent stiffness against finite
differences of the load, and the 0.9 power law."""

import math

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.roller_bearing import contact_deflection, roller_bearing_stiffness


def test_many_rollers_give_stribecks_line_contact_constant():
    # independent published number: Q_max = 4.08 F_r / (Z cos α) for line contact, zero clearance
    # (Harris & Kotzalas, ch. 7); 0.5 % for Z = 40
    b = roller_bearing_stiffness(5e5, 40, 0.05, 8.0, rows=2)
    assert b.stribeck == pytest.approx(4.08, rel=5e-3)


def test_tangent_radial_stiffness_equals_finite_difference_and_power_law():
    f, z, l, a = 6.9e5, 23, 0.05, 7.2
    b = roller_bearing_stiffness(f, z, l, a)
    db = roller_bearing_stiffness(f * 1.001, z, l, a).radial_deflection_m - \
        roller_bearing_stiffness(f * 0.999, z, l, a).radial_deflection_m
    assert b.radial_n_per_m == pytest.approx(0.002 * f / db, rel=2e-3)          # dF/dδ by differences
    assert b.radial_n_per_m == pytest.approx(f / (0.9 * b.radial_deflection_m), rel=2e-2)   # δ ∝ F^0.9
    # axial over radial ≈ 2 tan²α for a loaded zone of ±90° (Σ k / Σ k cos²ψ ≈ 2)
    assert b.axial_n_per_m / b.radial_n_per_m == pytest.approx(2 * math.tan(math.radians(a)) ** 2, rel=0.15)
    assert roller_bearing_stiffness(f, z, l, 0.0, rows=1).axial_n_per_m == 0.0


def test_palmgren_deflection_and_bad_input():
    # δ = 3.84e-5 Q^0.9 / l^0.8 mm: Q = 10 kN, l = 20 mm → 3.84e-5 · 10^3.6 / 20^0.8 mm
    assert float(contact_deflection(1e4, 0.02)) == pytest.approx(1e-3 * 3.84e-5 * 1e4 ** 0.9 / 20 ** 0.8, rel=1e-12)
    with pytest.raises(ParameterError, match="contact_angle_deg"):
        roller_bearing_stiffness(1e5, 20, 0.05, 60.0)
    assert np.isfinite(roller_bearing_stiffness(1e3, 20, 0.05, 10.0).radial_n_per_m)
