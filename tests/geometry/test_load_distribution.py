"""Static load distribution: balance, herringbone load sharing, tilt and crowning patterns, axial float."""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.geometry.load_distribution import (cycle_load_distribution, pair_load_distribution,
                                                     static_load_distribution)
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.inputs.gears import GearPair, HelicalGear

MN, BETA = 0.025, math.radians(26.0)
T1 = 560e3 * 25 / 32  # seed 002/003: 560 kN·m on the output shaft → pinion torque [N·m]
TILT = math.radians(0.03)  # seed 003 axis tilt


@pytest.fixture(scope="module")
def pair(seed002_pair):
    return seed002_pair


@pytest.fixture(scope="module")
def halves(pair):
    return herringbone_slices(pair, 24, shape="smooth")


def balance_error(res, geom, torque):
    """Relative error of r_b1 cos β_b Σ F = T1."""
    return abs(res.total_force * geom.rb1 * math.cos(geom.beta_b) / torque - 1.0)


def test_perfect_pair_equal_halves_uniform_face(halves):
    geom = halves[0].geometry
    res = static_load_distribution(halves, T1)
    f_n = T1 / (geom.rb1 * math.cos(geom.beta_b))
    for h in ("L", "R"):
        assert res.share[h] == pytest.approx(0.5, abs=1e-12)
        assert np.allclose(res.forces[h], f_n / (2 * 24), rtol=1e-12)
    # rigid approach: δ = cos β_b x on every slice, Σ k δ = F_n → x = F_n / (2 k_mean cos β_b)
    assert res.approach == pytest.approx(f_n / (2 * halves[0].k_mean * math.cos(geom.beta_b)), rel=1e-12)
    assert abs(res.axial_shift) < 1e-15 and abs(res.axial_force) < 1e-9 * f_n
    assert balance_error(res, geom, T1) < 1e-12


@pytest.mark.parametrize("floating", [True, False])
@pytest.mark.parametrize("phase", [None, 0.0, 0.37])
def test_sum_balances_torque(halves, floating, phase):
    geom = halves[0].geometry
    devs = [HalfDeviation("pinion", "L", tilt_in_plane=TILT, eccentricity=0.2e-3, crowning=20e-6),
            HalfDeviation("gear", "R", te_harmonics=((1, 5e-6, 0.1),), lead_slope=10e-6)]
    for torque in (T1, 0.02 * T1):  # heavy and light load (the light one lifts slices off)
        res = static_load_distribution(halves, torque, devs, mesh_phase=phase, theta_pinion=0.7,
                                       floating=floating)
        assert balance_error(res, geom, torque) < 1e-9
        assert all((f >= 0).all() for f in res.forces.values())
        # complementarity: active slices have F = k (cos β_b x + s sin β_b w − g) with one (x, w)
        for h, sl in zip(("L", "R"), halves):
            d = (math.cos(geom.beta_b) * res.approach + sl.hand * math.sin(geom.beta_b) * res.axial_shift
                 - res.gap[h])
            assert np.allclose(res.forces[h], res.stiffness[h] * np.maximum(d, 0), rtol=1e-10, atol=1e-9 * torque)
        if floating:
            assert res.share["L"] == pytest.approx(0.5, abs=1e-12)  # axial balance ⇔ equal halves


def test_tilt_shifts_load_to_one_end(halves):
    """Pinion axis end at +ζ leaning along t closes the gap there (g = −γ ζ cos β_b + const): while all
    slices carry load the force rises linearly by k_s γ cos β_b per metre of face."""
    geom = halves[0].geometry
    res = static_load_distribution(halves, T1, [HalfDeviation("pinion", "L", tilt_in_plane=TILT)])
    fl, fr = res.forces["L"], res.forces["R"]
    ks = halves[0].k_mean / 24
    assert (fl > 0).all() and np.all(np.diff(fl) > 0)
    assert np.allclose(np.diff(fl), ks * TILT * math.cos(geom.beta_b) * np.diff(res.zeta), rtol=1e-10)
    assert np.ptp(fr) < 1e-9 * fr.mean()  # the perfect half stays uniform
    # reversing the tilt moves the peak to the other end
    res2 = static_load_distribution(halves, T1, [HalfDeviation("pinion", "L", tilt_in_plane=-TILT)])
    assert res2.forces["L"].argmax() == 0 and res.forces["L"].argmax() == 23


def test_crowning_concentrates_load_in_the_middle(halves):
    devs = [HalfDeviation("gear", h, crowning=50e-6) for h in ("L", "R")]
    for torque in (T1, 0.05 * T1):
        res = static_load_distribution(halves, torque, devs)
        f = res.forces["L"]
        assert np.allclose(f, f[::-1], rtol=1e-10)  # symmetric
        assert f[11] == f.max() and f[11] > 1.05 * f[0]
        assert res.peak_load_factor("L") > 1.0
    # at low load the ends lift off: the contact width shrinks
    light = static_load_distribution(halves, 0.05 * T1, devs)
    assert light.forces["L"][0] == 0.0 and light.forces["L"][11] > 0.0


def test_float_shares_a_one_sided_deviation(halves):
    """A uniform gap g0 on half L (eccentricity at a fixed angle): the floating pinion shifts axially by
    w = g0 / (2 s_L sin β_b) so that both halves carry T1/2; held axially, L carries
    F_L − F_R = −k_mean g0 more (all slices in contact)."""
    geom = halves[0].geometry
    dev = HalfDeviation("pinion", "L", eccentricity=0.2e-3)
    g0 = -0.2e-3 * math.cos(geom.beta_b) * math.sin(geom.alpha_wt)  # at θ = 0, ψ = 0
    fl = static_load_distribution(halves, T1, [dev], floating=True)
    assert fl.share["L"] == pytest.approx(0.5, abs=1e-12)
    assert fl.axial_shift == pytest.approx(g0 / (2 * halves[0].hand * math.sin(geom.beta_b)), rel=1e-10)
    assert np.allclose(fl.forces["L"], fl.forces["R"], rtol=1e-10)
    fixed = static_load_distribution(halves, T1, [dev], floating=False)
    assert fixed.axial_shift == 0.0
    fl_, fr_ = fixed.forces["L"].sum(), fixed.forces["R"].sum()
    assert fl_ - fr_ == pytest.approx(-halves[0].k_mean * g0, rel=1e-10)
    assert abs(fixed.axial_force) > 1e3  # the bearings now take an axial force


def test_tilt_without_float_unequal_shares(halves):
    dev = [HalfDeviation("pinion", "L", tilt_in_plane=TILT)]
    fixed = static_load_distribution(halves, T1, dev, floating=False)
    flo = static_load_distribution(halves, T1, dev, floating=True)
    assert abs(fixed.share["L"] - 0.5) > 0.01
    assert flo.share["L"] == pytest.approx(0.5, abs=1e-12)


def test_static_te_over_cycle_is_inverse_mesh_stiffness(halves):
    """Perfect pair, all slices loaded: x(φ) = F_n / (K(φ) cos β_b) with K the gear-total stiffness."""
    geom = halves[0].geometry
    cyc = cycle_load_distribution(halves, T1, n_phases=8)
    f_n = T1 / (geom.rb1 * math.cos(geom.beta_b))
    k_tot = halves[0].total(cyc.mesh_phase) + halves[1].total(cyc.mesh_phase)
    assert np.allclose(cyc.approach, f_n / (k_tot * math.cos(geom.beta_b)), rtol=1e-10)
    assert cyc.static_te_peak_to_peak > 0
    assert np.allclose(cyc.share["L"], 0.5, atol=1e-12)


def test_helical_pair_and_bad_input(pair):
    hel = GearPair(HelicalGear(25, MN, BETA, hand=1, face_width=0.24), HelicalGear(32, MN, BETA, hand=-1, face_width=0.24))
    sl = HelixSlices.from_pair(hel, 10)
    res = static_load_distribution(sl, T1)
    geom = sl.geometry
    assert res.halves == ("L",) and balance_error(res, geom, T1) < 1e-12
    # a single helix pushes axially: F_a = F_n sin β_b
    assert abs(res.axial_force) == pytest.approx(res.total_force * math.sin(geom.beta_b), rel=1e-12)
    with pytest.raises(ValueError, match="floating"):
        static_load_distribution(sl, T1, floating=True)
    with pytest.raises(ValueError, match="torque"):
        static_load_distribution(sl, -1.0)
    with pytest.raises(ValueError, match="slices"):
        static_load_distribution((sl, sl), T1)
    assert pair_load_distribution(pair, T1, n_slices=8).share["R"] == pytest.approx(0.5, abs=1e-12)


def test_eccentricity_over_a_revolution_converges_and_balances(halves):
    """Over a pinion revolution the held share of L follows the eccentricity gap g0(θ) = −e cos β_b
    sin(θ + α_wt): F_L − F_R = −k_mean g0 while every slice is loaded; floating, w = g0 / (2 s_L sin β_b)."""
    geom = halves[0].geometry
    e = 0.2e-3
    dev = [HalfDeviation("pinion", "L", eccentricity=e)]
    f_n = T1 / (geom.rb1 * math.cos(geom.beta_b))
    for th in np.linspace(0, 2 * np.pi, 13):
        g0 = -e * math.cos(geom.beta_b) * math.sin(th + geom.alpha_wt)
        held = static_load_distribution(halves, T1, dev, theta_pinion=th, floating=False)
        assert (held.share["L"] - held.share["R"]) * f_n == pytest.approx(-halves[0].k_mean * g0, rel=1e-9, abs=1e-6)
        flo = static_load_distribution(halves, T1, dev, theta_pinion=th, floating=True)
        assert flo.axial_shift == pytest.approx(g0 / (2 * halves[0].hand * math.sin(geom.beta_b)), rel=1e-9, abs=1e-15)
        assert balance_error(held, geom, T1) < 1e-9 and balance_error(flo, geom, T1) < 1e-9


def test_internal_helical_mesh_balance_and_tilt_slope():
    pin = HelicalGear(21, 0.004, math.radians(20.0), hand=1, face_width=0.05)
    ring = HelicalGear(81, 0.004, math.radians(20.0), hand=1, face_width=0.05, internal=True)
    sl = HelixSlices.from_pair(GearPair(pin, ring), 10)
    geom = sl.geometry
    tilt = 1e-4
    res = static_load_distribution(sl, 500.0, [HalfDeviation("gear", "L", tilt_in_plane=tilt, eccentricity=1e-5)])
    assert balance_error(res, geom, 500.0) < 1e-12
    # a gear (ring) lean along +t opens the gap at +ζ: the force falls by k_s γ cos β_b per metre
    f = res.forces["L"]
    assert (f > 0).all()
    assert np.allclose(np.diff(f), -sl.k_mean / 10 * tilt * math.cos(geom.beta_b) * np.diff(res.zeta), rtol=1e-10)
