"""ISO 21771 geometry: identities, an independent geometric construction, seed 002 numbers."""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import (base_helix_angle, frequencies, inv, inv_inverse, mesh_frame, pair_geometry,
                                           static_forces, tooth_normal, transverse_pressure_angle)
from gearbox_mbs.inputs.gears import GearPair, HelicalGear, HerringboneGear

deg = math.radians


def seed002_pair():
    """Seed 002/003: 25/32 teeth, m_n = 25 mm, β = 26°, α_n = 20°, 240 mm per helix, 250 mm gap."""
    p = HerringboneGear(25, 0.025, deg(26), 0.24, 0.25, hand_left=1)
    g = HerringboneGear(32, 0.025, deg(26), 0.24, 0.25, hand_left=-1)
    return GearPair(p, g)


def helical_pair(z1, z2, beta_deg=15.0, x1=0.0, x2=0.0, a=None, internal=False, mn=0.004, b=0.04):
    kw = dict(normal_module=mn, helix_angle=deg(beta_deg), face_width=b)
    p = HelicalGear(z1, hand=1, profile_shift=x1, **kw)
    g = HelicalGear(z2, hand=1 if internal else -1, profile_shift=x2, internal=internal, **kw)
    return GearPair(p, g, center_distance=a)


def test_involute_inverse_roundtrip():
    for a in (0.1, 0.35, 0.6, 1.0):
        assert inv_inverse(float(inv(a))) == pytest.approx(a, abs=1e-12)


def test_angle_identities():
    # tan β_b = tan β cos α_t is the same base helix angle as sin β_b = sin β cos α_n (ISO 21771)
    for an, b in ((deg(20), deg(26)), (deg(25), deg(10)), (deg(17.5), deg(40))):
        at = transverse_pressure_angle(an, b)
        assert math.atan(math.tan(b) * math.cos(at)) == pytest.approx(base_helix_angle(an, b), abs=1e-14)
        # normal/transverse relation: tan α_n = tan α_t cos β
        assert math.tan(at) * math.cos(b) == pytest.approx(math.tan(an), rel=1e-14)


def test_seed002_numbers():
    g = pair_geometry(seed002_pair())
    assert g.d1 == pytest.approx(25 * 0.025 / math.cos(deg(26)), rel=1e-14)
    assert g.center_distance == pytest.approx(0.025 * 57 / (2 * math.cos(deg(26))), rel=1e-12)  # 0.79273 m
    assert g.db1 == pytest.approx(g.d1 * math.cos(g.alpha_t), rel=1e-14)
    assert g.eps_beta == pytest.approx(0.24 * math.sin(deg(26)) / (math.pi * 0.025), rel=1e-14)
    assert 1.3 < g.eps_alpha < 1.6  # a 25/32 standard-rack pair: typical 1.4
    f = frequencies(g, 600.0)
    assert f["mesh_frequency_hz"] == pytest.approx(250.0)  # the seed's GMF at 600 rpm (see validation/gearbox_exudyn.md)
    assert f["f_shaft2_hz"] == pytest.approx(7.8125)  # the seed's 7.81 Hz output-shaft line


def _path_of_contact_by_construction(g):
    """Length of the line of action inside both tip circles, intersected numerically (no ISO formula)."""
    fr = mesh_frame(g)
    c_p = fr["pitch_point"][:2]
    t = fr["t"][:2]
    centre2 = (g.center_distance * fr["e_c"])[:2]

    def roots(centre, r):
        # |c_p + s t − centre|² = r² → s² + 2 s t·(c_p − centre) + |c_p − centre|² − r² = 0
        d = c_p - centre
        bq, cq = 2 * t @ d, d @ d - r**2
        disc = math.sqrt(bq * bq - 4 * cq)
        return sorted(((-bq - disc) / 2, (-bq + disc) / 2))

    s1 = roots(np.zeros(2), g.da1 / 2)
    s2 = roots(centre2, g.da2 / 2)
    if g.internal:
        # the active path lies inside the pinion tip circle and outside the ring tip circle: it starts
        # where the line leaves the ring tip circle on the approach side (s ≤ 0)
        lo = max(s1[0], [r for r in s2 if r <= 0][-1])
        hi = s1[1]
        return hi - lo
    return min(s1[1], s2[1]) - max(s1[0], s2[0])


@pytest.mark.parametrize("case", [dict(z1=25, z2=32, beta_deg=26), dict(z1=17, z2=103, beta_deg=15.8, x1=0.145),
                                  dict(z1=20, z2=40, beta_deg=0.0), dict(z1=32, z2=100, beta_deg=23.9, internal=True),
                                  dict(z1=21, z2=60, beta_deg=12, x1=0.3, x2=0.2)])
def test_path_of_contact_matches_construction(case):
    g = pair_geometry(helical_pair(**case))
    assert g.g_alpha == pytest.approx(_path_of_contact_by_construction(g), rel=1e-10)


def test_working_pressure_angle_and_centre_distance():
    # a_w cos α_wt = a cos α_t; the zero-backlash distance for x1 + x2 gives back the same α_wt
    g0 = pair_geometry(helical_pair(21, 60, 12, x1=0.3, x2=0.2))
    a_ref = 0.004 * 81 / (2 * math.cos(deg(12)))
    assert g0.center_distance * math.cos(g0.alpha_wt) == pytest.approx(a_ref * math.cos(g0.alpha_t), rel=1e-13)
    g1 = pair_geometry(helical_pair(21, 60, 12, x1=0.3, x2=0.2, a=g0.center_distance))
    assert g1.alpha_wt == pytest.approx(g0.alpha_wt, abs=1e-12)
    # a larger centre distance opens the working pressure angle and shortens the path of contact
    g2 = pair_geometry(helical_pair(21, 60, 12, x1=0.3, x2=0.2, a=g0.center_distance + 1e-3))
    assert g2.alpha_wt > g0.alpha_wt and g2.eps_alpha < g0.eps_alpha


def test_internal_centre_distance():
    g = pair_geometry(helical_pair(32, 100, 23.9, internal=True))
    assert g.center_distance == pytest.approx((g.d2 - g.d1) / 2, rel=1e-13)
    assert g.dw2 - g.dw1 == pytest.approx(2 * g.center_distance, rel=1e-13)
    assert g.da2 < g.d2 < g.df2  # ring: tip inside, root outside the reference circle


def test_static_forces_balance_torque_and_axial_identity():
    g = pair_geometry(seed002_pair())
    T1 = 560e3 * 25 / 32
    f = static_forces(g, T1, n_halves=2)
    # two halves, each F_n along its normal: torque about the pinion axis = 2 F_n cos β_b r_b1
    assert 2 * f["F_n"] * math.cos(g.beta_b) * g.rb1 == pytest.approx(T1, rel=1e-13)
    # F_a = F_t tan β_w with tan β_w = tan β_b / cos α_wt (helix angle at the working circle)
    assert f["F_a"] == pytest.approx(f["F_t"] * math.tan(g.beta_b) / math.cos(g.alpha_wt), rel=1e-13)
    assert math.hypot(f["F_t"], f["F_r"]) == pytest.approx(f["F_bt"], rel=1e-13)


@pytest.mark.parametrize("internal", [False, True])
@pytest.mark.parametrize("drive", [1, -1])
def test_line_of_action_follows_pinion_surface(internal, drive):
    """At every point of the line of action the pinion surface speed along t is ω r_b1 (drive sense)."""
    g = pair_geometry(helical_pair(32, 100, 20, internal=True) if internal else helical_pair(25, 40, 20))
    fr = mesh_frame(g, center_direction=(0.6, 0.8), drive_sign=drive)
    assert np.linalg.norm(fr["t"]) == pytest.approx(1.0)
    for s in (-0.01, 0.0, 0.004):
        P = fr["pitch_point"] + s * fr["t"]
        v = np.cross(drive * fr["e_z"], P)  # pinion spinning in its drive sense at 1 rad/s
        assert v @ fr["t"] == pytest.approx(g.rb1, rel=1e-12)
    # the force on the gear pushes it away from the pinion axis at the pitch point (separating force)
    assert fr["t"] @ fr["e_p"] == pytest.approx(math.sin(g.alpha_wt), rel=1e-12)


def test_tooth_normals_of_herringbone_halves():
    g = pair_geometry(seed002_pair())
    nL, nR = tooth_normal(g, +1), tooth_normal(g, -1)
    assert np.linalg.norm(nL) == pytest.approx(1.0) and np.linalg.norm(nR) == pytest.approx(1.0)
    assert nL[2] == pytest.approx(-nR[2]) and abs(nL[2]) == pytest.approx(math.sin(g.beta_b))
    assert nL[:2] == pytest.approx(nR[:2])  # equal transverse parts: equal loads → axial forces cancel


def test_right_hand_pinion_thrust_direction():
    """The drive flank of a right-hand pinion at the pitch point on +x faces (0, 1, −tan β) (tooth line
    (0, tan β, 1) of a right-hand helix ⟂ radial): the force on the gear has a −z component."""
    g = pair_geometry(helical_pair(25, 40, 20))
    n = tooth_normal(g, +1)
    flank = np.array([0.0, 1.0, -math.tan(g.helix_angle)])
    assert n[2] < 0 and np.sign(n[2]) == np.sign(flank[2])
    assert tooth_normal(g, +1, drive_sign=-1)[2] > 0  # reversed rotation: the other flank, opposite thrust
