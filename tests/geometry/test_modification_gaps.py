"""Tooth micro-geometry as per-slice gaps of the dynamic mesh law (``HalfDeviation.modification``).

References (each test says which): the loaded STE of :mod:`gearbox_mbs.geometry.loaded_contact` (per tooth
pair contact points, its own Newton solver) against the slice statics of
:mod:`gearbox_mbs.geometry.load_distribution` fed with the slice gaps the mesh element uses (two independent
routes to the same static TE); the slices' own strip integrals (identity); the unmodified deviation
(identity); Harris's design-load closed form (independent, literature); central finite differences.
"""

import json
import math

import numpy as np
import pytest

from gearbox_mbs.contact.mesh_force import SlicedHalfMesh, half_mesh_geometry
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.deviations import (HalfDeviation, modification_deviations, modification_gap, pair_weights,
                                             slice_gap, slice_gap_flanks)
from gearbox_mbs.geometry.load_distribution import static_load_distribution
from gearbox_mbs.geometry.loaded_contact import loaded_contact
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.geometry.tooth_modifications import (FlankModification, ResolvedFlank, iso1328_pitch_deviations,
                                                      profile_layout, symmetric_modifications)
from gearbox_mbs.inputs.gears import GearPair, HelicalGear
from gearbox_mbs.io import strict_json_dumps

T1 = 560e3 * 25 / 32   # seed 002/003 pinion torque [N·m]
UM = 1e-6


@pytest.fixture(scope="module")
def spur():
    """A spur pair 25/32, m 5 mm, b 50 mm (ε_α = 1.64)."""
    return GearPair(HelicalGear(25, 0.005, 0.0, face_width=0.05), HelicalGear(32, 0.005, 0.0, face_width=0.05))


def _mixed_modifications(geom):
    """Every kind of modification at once, different on the halves and gears (transverse amounts [m])."""
    pitch, _ = iso1328_pitch_deviations(geom, "pinion", 6, seed=7)
    return [FlankModification("pinion", "L", tip_relief=60 * UM, root_relief=15 * UM, root_relief_shape="parabolic",
                              lead_crowning=10 * UM, profile_crowning=4 * UM, pitch_deviation=pitch),
            FlankModification("pinion", "R", tip_relief=40 * UM, helix_slope=20 * UM, end_relief=12 * UM,
                              end_relief_length=0.03, profile_slope=-6 * UM),
            FlankModification("gear", "L", tip_relief=50 * UM, tip_relief_shape="parabolic"),
            FlankModification("gear", "R", tip_relief=60 * UM, lead_crowning=8 * UM)]


# ------------------------------------------------------------------------------------- identities
def test_zero_modification_leaves_the_deviation_gaps_unchanged(seed002_pair):
    """Identity: a modification with zero amounts (but set shapes and starts) added to a deviation with TE,
    crowning, slopes, tilt and eccentricity gives bit-identical drive and back gaps and derivatives; so does a
    real modification of the other half."""
    left, _ = herringbone_slices(seed002_pair, 9, shape="smooth")
    geom = left.geometry
    base = dict(gear="gear", half="L", te_harmonics=((1, 3 * UM, 0.4),), crowning=5 * UM, lead_slope=2 * UM,
                profile_slope=3 * UM, tilt_in_plane=1e-4, tilt_rotating=True, eccentricity=2e-5)
    lay = profile_layout(geom, "gear")
    d_tip = 2 * math.hypot(lay.rb, 0.5 * (lay.rho_sap + lay.rho_tip))     # mid-profile start of the relief
    zero = FlankModification("gear", "L", tip_relief_shape="parabolic", root_relief_shape="parabolic",
                             tip_relief_start_diameter=d_tip, end_relief_shape="parabolic")
    plain = [HalfDeviation(**base)]
    with_zero = [HalfDeviation(**base, modification=zero)]
    other_half = plain + [HalfDeviation("gear", "R", modification=FlankModification("gear", "R", tip_relief=50 * UM))]
    assert with_zero[0].modification != ()          # the shapes and start are kept ...
    for phase, th1, th2 in ((0.13, 0.3, -0.2), (3.71, 1.9, -1.4), (-2.2, -0.5, 0.4)):
        ref = slice_gap_flanks(plain, "L", left, phase, th1, th2)
        for devs in (with_zero, other_half):
            got = slice_gap_flanks(devs, "L", left, phase, th1, th2)
            for a, b in zip(ref, got):
                assert np.array_equal(a, b)         # ... and change nothing


def test_lead_modification_equals_the_normal_crowning_and_slope(seed002_pair):
    """Identity between the two routes to a lead modification: FlankModification (transverse) lead crowning
    C and helix slope f give, on the drive flank, HalfDeviation(crowning = C cos β_b, lead_slope = f cos β_b);
    the modification leaves the back flank free (a drive-flank micro-geometry)."""
    left, _ = herringbone_slices(seed002_pair, 11, shape="smooth")
    cb = math.cos(left.geometry.beta_b)
    mod = FlankModification("pinion", "L", lead_crowning=30 * UM, helix_slope=-12 * UM)
    via_mod = slice_gap_flanks(modification_deviations([mod]), "L", left, 0.37, 0.1, -0.1)
    via_dev = slice_gap([HalfDeviation("pinion", "L", crowning=30 * UM * cb, lead_slope=-12 * UM * cb)], "L", left,
                        0.37, 0.1, -0.1)
    np.testing.assert_allclose(via_mod[0], via_dev[0], rtol=1e-12, atol=1e-20)
    assert np.all(via_mod[1] == 0) and np.all(via_mod[2] == 0)      # phase-independent
    assert all(np.all(v == 0) for v in via_mod[3:])                 # back flank untouched


@pytest.mark.parametrize("shape, average, n", [("constant", True, 20), ("smooth", True, 7), ("smooth", True, 1),
                                               ("constant", True, 1), ("smooth", False, 13), ("constant", False, 5)])
def test_pair_weights_sum_to_the_slice_stiffness(seed002_pair, shape, average, n):
    """Identity: the per-pair strip integrals k_s Σ_n w_jn are the slices' own stiffness k_j and dk_j/dφ
    (HelixSlices integrates the periodic sum over the strip, the pairs are summed here one by one)."""
    sl = HelixSlices.from_pair(seed002_pair, n, shape=shape, average=average, phase_offset=0.3)
    for phase in (0.0, 0.21, 0.5, 0.93, 0.99999, 7.4):
        u, pair, w, dw = pair_weights(sl, phase)
        k, dk = sl.stiffness(phase)
        np.testing.assert_allclose(sl.k_single * w.sum(axis=1), k, rtol=1e-12, atol=1e-9 * sl.k_single)
        np.testing.assert_allclose(sl.k_single * dw.sum(axis=1), dk, rtol=1e-12, atol=1e-9 * sl.k_single)
        np.testing.assert_array_equal(np.round(sl.slice_phase(phase)[:, None] - u).astype(int), pair)


# ------------------------------------------------------------------------------------- two routes to the STE
@pytest.mark.parametrize("shape", ["smooth", "constant"])
def test_slice_gaps_reproduce_the_loaded_ste(seed002_pair, shape):
    """Two independent routes, same physics: the loaded STE of ``loaded_contact`` (one contact point per tooth
    pair and slice, the pair gaps of the modifications, its own damped Newton; no corner contact, as the
    slices carry no stiffness beyond the path) against the slice statics of ``static_load_distribution``
    (one spring per slice, the gap of ``HalfDeviation.modification`` that the mesh element uses) for a
    floating herringbone pinion with tip, root and end relief, crowning, slopes and ISO 1328 pitch deviations.
    At T1 every pair touches (checked), where the slice law is exact: same STE and axial shift to round-off."""
    left, right = herringbone_slices(seed002_pair, 12, shape=shape)
    mods = _mixed_modifications(left.geometry)
    phases = 0.37 + np.arange(18) / 6.0           # three mesh cycles (different pinion teeth)
    lc = loaded_contact((left, right), T1, mods, n_positions=6, n_cycles=3, start_phase=0.37,
                        extended_contact=False)
    assert np.all(lc.points["force"] > 0)        # every pair touches: the regime where the slice law is exact
    devs = modification_deviations(mods)
    for i, phi in enumerate(phases):
        r = static_load_distribution((left, right), T1, devs, mesh_phase=phi)
        assert r.approach == pytest.approx(lc.approach[i], rel=1e-10, abs=1e-15)
        assert r.axial_shift == pytest.approx(lc.axial_shift[i], rel=1e-8, abs=1e-13)
    assert np.ptp(lc.approach) > 5 * UM          # the modifications do change the STE (not a trivial match)


def test_below_the_design_load_the_slice_law_keeps_harris_peak_to_peak(spur):
    """Long linear tip relief C on both gears of a spur pair (constant single-pair stiffness k_p). Harris's
    closed form (Harris 1958; Smith 2003 ch. 2; independent) p-p = |F − F_d|/(2 k_p), F_d = k_p C, holds for
    the slice law at every load, but its waveform equals the exact per-pair contact only at and above F_d:
    below, a relieved pair lifts off in the exact solution and the slice law (one spring, weighted gap)
    cannot (the documented limit of one spring per slice)."""
    sl = HelixSlices.from_pair(spur, 4, shape="constant")
    kp = sl.k_single * sl.n_slices
    c = 20 * UM
    mods = symmetric_modifications(halves=("L",), tip_relief=c)
    devs = modification_deviations(mods)
    fd = kp * c
    phases = np.arange(100) / 100
    for r in (0.4, 1.0, 1.5):
        x = np.array([static_load_distribution(sl, r * fd * sl.geometry.rb1, devs, mesh_phase=p).approach
                      for p in phases])
        assert np.ptp(x) == pytest.approx(abs(r - 1) * fd / (2 * kp), abs=1e-12)
        exact = loaded_contact(sl, r * fd * sl.geometry.rb1, mods, n_positions=100, extended_contact=False)
        if r >= 1:
            np.testing.assert_allclose(x, exact.approach, rtol=0, atol=1e-13)
        else:
            assert np.abs(x - exact.approach).max() > 0.1 * c   # below F_d the waveforms differ


# ------------------------------------------------------------------------------------- derivative, errors
def test_modification_gap_derivative_against_finite_differences(seed002_pair):
    """dg/dθ_pinion of the slice gap (through the mesh phase: weights and pair gaps) against central finite
    differences (smooth shape: C¹ weights; parabolic reliefs and profile crowning: C¹ pair gaps)."""
    left, _ = herringbone_slices(seed002_pair, 10, shape="smooth")
    z1 = left.geometry.z1
    mods = [FlankModification("pinion", "L", tip_relief=50 * UM, tip_relief_shape="parabolic", profile_crowning=5 * UM),
            FlankModification("gear", "L", root_relief=20 * UM, root_relief_shape="parabolic", profile_slope=4 * UM)]
    devs = modification_deviations(mods)
    h = 1e-7
    for th in (0.05, 0.31, 1.17):
        _, d1, d2 = slice_gap(devs, "L", left, z1 * th / (2 * math.pi), th, -th * 25 / 32)
        gp = slice_gap(devs, "L", left, z1 * (th + h) / (2 * math.pi), th + h, -th * 25 / 32)[0]
        gm = slice_gap(devs, "L", left, z1 * (th - h) / (2 * math.pi), th - h, -th * 25 / 32)[0]
        np.testing.assert_allclose(d1, (gp - gm) / (2 * h), rtol=1e-5, atol=1e-9 * np.abs(d1).max())
        assert np.all(d2 == 0)
    _, dg0 = modification_gap(devs[0], left, 0.4)
    assert np.abs(dg0).max() > 0                 # the gap does vary with the phase
    # the one-pass profile gap and slope are the separate ones
    for mod in (mods[0], mods[1], FlankModification("gear", "L", tip_relief=30 * UM, root_relief=10 * UM)):
        flank = ResolvedFlank(mod, left.geometry)
        lo, hi = sorted((flank.layout.rho_sap, flank.layout.rho_tip))
        rho = np.linspace(lo - 0.01, hi + 0.01, 301)
        g1, d1 = flank.profile_with_derivative(rho)
        np.testing.assert_allclose(g1, flank.profile(rho), rtol=1e-14, atol=1e-20)
        np.testing.assert_allclose(d1, flank.profile_derivative(rho), rtol=1e-14, atol=1e-20)


def test_modification_checks():
    """A modification of another gear or half, an unknown field, and a bad amount are refused; the stored form
    is JSON-able pairs that rebuild the modification."""
    mod = FlankModification("pinion", "R", tip_relief=30 * UM)
    with pytest.raises(ParameterError, match="modification.half"):
        HalfDeviation("pinion", "L", modification=mod)
    with pytest.raises(ParameterError, match="modification"):
        HalfDeviation("pinion", "L", modification={"tip_reliefs": 1e-5})
    with pytest.raises(ParameterError, match="tip_relief"):
        HalfDeviation("pinion", "L", modification={"tip_relief": -1e-5})
    dev = HalfDeviation("pinion", "R", modification=mod)
    assert dev.modification == (("tip_relief", 30 * UM),)
    assert dev.flank_modification == mod
    assert HalfDeviation("pinion", "R", modification=dict(dev.modification)) == dev
    # the results metadata stores HalfDeviation.__dict__ as JSON: it reads back into the same deviation
    pitched = HalfDeviation("gear", "L", modification=FlankModification("gear", "L", tip_relief=2e-5,
                                                                        pitch_deviation=(1e-6, -2e-6) * 16))
    assert HalfDeviation(**json.loads(strict_json_dumps(pitched.__dict__))) == pitched


# ------------------------------------------------------------------------------------- the mesh element itself
def test_mesh_element_force_at_the_loaded_ste_balances_the_torque(seed002_pair):
    """Route through the dynamic element: a single helix with tip relief, crowning and pitch deviations. The
    pinion of ``SlicedHalfMesh`` (the gap callable built as the builder builds it) is turned by the loaded
    STE x(φ) of ``loaded_contact`` (held pinion, every pair touching) against the gear at its nominal angle;
    the element's slice forces then sum to the torque's normal force T1/(r_b1 cos β_b) at every phase."""
    sl = HelixSlices.from_pair(seed002_pair, 10, shape="smooth")
    g = sl.geometry
    pitch, _ = iso1328_pitch_deviations(g, "gear", 7, seed=3)
    mods = [FlankModification("pinion", "L", tip_relief=70 * UM, lead_crowning=15 * UM),
            FlankModification("gear", "L", tip_relief=70 * UM, pitch_deviation=pitch)]
    torque = 0.5 * T1
    lc = loaded_contact(sl, torque, mods, n_positions=5, n_cycles=2, start_phase=0.11, extended_contact=False)
    assert np.all(lc.points["force"] > 0)
    devs = modification_deviations(mods)
    dphase = g.z1 / (2 * math.pi)      # mesh cycles per rad of the pinion (drive +1)
    geo = half_mesh_geometry([0, 0, 0], [g.center_distance, 0, 0], +1, g.alpha_wt, g.beta_b, sl.hand, 0.5 * g.dw1,
                             sl.zeta, ra1=0.5 * g.da1, ra2=0.5 * g.da2, rb1=g.rb1, rb2=g.rb2, r_w2=0.5 * g.dw2,
                             p_bt=g.p_bt, phase=sl.slice_phase(0.0), teeth1=g.z1)

    def stiffness(phi1):
        k, dk = sl.stiffness(phi1 * dphase)
        return k, dk * dphase

    def gap(phi1, phi2):
        return slice_gap_flanks(devs, "L", sl, phi1 * dphase, phi1, phi2, 1)

    p_ref = np.array([math.cos(-math.pi / 4), 0.0, math.sin(-math.pi / 4), 0.0])   # node axis x → global z
    el = SlicedHalfMesh(geo, stiffness, gap, p_ref, p_ref, None, half_backlash=1e-3)
    normal_force = torque / (g.rb1 * math.cos(g.beta_b))
    for phi, x in zip(lc.mesh_phase, lc.approach):
        th = phi / dphase                 # actual pinion angle: the gaps of the loaded STE's phase
        e1 = x / g.rb1                    # spin deviation that turns the pinion by the STE
        el.nominal = lambda t, a=th - e1: (a, -a * g.z1 / g.z2, 1.0, -g.z1 / g.z2)
        q = np.zeros(14)
        q[3:7] = _spin_quaternion(p_ref, th) - p_ref
        q[10:14] = _spin_quaternion(p_ref, -(th - e1) * g.z1 / g.z2) - p_ref
        w, w_t, _, phis, om, _ = el.small_motion(q, np.zeros(14), 0.0)
        st = el.slices(w, w_t, phis, om)
        assert st["F"].sum() == pytest.approx(normal_force, rel=1e-9)


def _spin_quaternion(p_ref, spin):
    """Euler parameters of a spin about global z [rad] composed with the node reference ``p_ref``."""
    c, s = math.cos(spin / 2), math.sin(spin / 2)
    a0, a1, a2, a3 = p_ref
    return np.array([c * a0 - s * a3, c * a1 - s * a2, c * a2 + s * a1, c * a3 + s * a0])
