"""Loaded tooth contact and static transmission error.

References (each test says which): the corner gap against a brute-force distance to the sampled involute
(independent method); the perfect pair's STE against the closed-form rectangular-shape stiffness
(independent closed form); the long-tip-relief design load of Harris (1958) / Smith (2003), written out
here for a spur pair (independent closed form); ISO 6336-1's K_Hβ closed forms (independent: they are the
Winkler model written by hand); torque balance and complementarity (invariants); mirror symmetry of a
symmetric herringbone pair (invariant); slice-count convergence; the uncoupled limit of the coupling.
"""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.corner_contact import corner_contact
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.loaded_contact import k_h_alpha, loaded_contact
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.geometry.tooth_modifications import (FlankModification, iso1328_pitch_deviations,
                                                      symmetric_modifications)
from gearbox_mbs.inputs.gears import GearPair, HelicalGear

T1 = 560e3 * 25 / 32   # seed 002/003 pinion torque [N·m]


@pytest.fixture(scope="module")
def geom(seed002_pair):
    return pair_geometry(seed002_pair)


@pytest.fixture(scope="module")
def spur():
    """A spur pair 25/32, m 5 mm, b 50 mm (ε_α = 1.64)."""
    return GearPair(HelicalGear(25, 0.005, 0.0, face_width=0.05), HelicalGear(32, 0.005, 0.0, face_width=0.05))


# ---------------------------------------------------------------------------------------------- corner geometry
def _brute_gap(geom, u):
    """Shortest distance from the tip corner to the mating involute, sampled and refined (independent of the
    parallel-involute formula used in corner_contact)."""
    aw, rb1, rb2 = geom.alpha_wt, geom.rb1, geom.rb2
    o2 = np.array([geom.center_distance, 0.0])
    rho_a = rb1 * math.tan(aw) - geom.g_f
    y = rho_a + u * geom.p_bt
    y2 = geom.center_distance * math.sin(aw) - y
    e = lambda p: np.array([math.cos(p), math.sin(p)])
    ep = lambda p: np.array([-math.sin(p), math.cos(p)])
    if u < 0:   # gear tip corner vs pinion flank
        s2 = math.sqrt(geom.da2 ** 2 / 4 - rb2 ** 2)
        psi2 = math.pi - aw + y2 / rb2
        corner = o2 + rb2 * e(psi2 - s2 / rb2) + s2 * ep(psi2 - s2 / rb2)
        psi0 = -aw + y / rb1
        curve = lambda L: rb1 * e(psi0 - L / rb1) + L * ep(psi0 - L / rb1)
    else:       # pinion tip corner vs gear flank
        s1 = math.sqrt(geom.da1 ** 2 / 4 - rb1 ** 2)
        psi1 = -aw + y / rb1
        corner = rb1 * e(psi1 - s1 / rb1) + s1 * ep(psi1 - s1 / rb1)
        psi0 = math.pi - aw + y2 / rb2
        curve = lambda L: o2 + rb2 * e(psi0 - L / rb2) + L * ep(psi0 - L / rb2)
    Ls = np.linspace(0.01, 0.4, 4001)
    d = [np.linalg.norm(curve(L) - corner) for L in Ls]
    i = int(np.argmin(d))
    r = minimize_scalar(lambda L: np.linalg.norm(curve(L) - corner), bracket=(Ls[i - 1], Ls[i], Ls[i + 1]),
                        tol=1e-14)
    return r.fun


def test_corner_gap_against_brute_force_distance(geom):
    ea = geom.eps_alpha
    us = np.array([-0.2, -0.08, -0.02, ea + 0.02, ea + 0.08, ea + 0.2])
    cc = corner_contact(geom, us)
    for u, g in zip(us, cc["gap"]):
        assert g == pytest.approx(_brute_gap(geom, u), rel=1e-6, abs=1e-10)   # sampled-curve distance
    on = corner_contact(geom, np.linspace(0.0, ea, 7))
    assert np.all(on["gap"] == 0.0) and np.all(on["lever"] == 1.0)


def test_corner_gap_grows_quadratically_and_lever_tends_to_one(geom):
    ea = geom.eps_alpha
    for sign, u0 in ((-1, 0.0), (1, ea)):
        g1, g2 = corner_contact(geom, np.array([u0 + sign * 0.004, u0 + sign * 0.002]))["gap"]
        assert g1 / g2 == pytest.approx(4.0, rel=0.01)   # tangent relative path: g ∝ Δu² (1 % at Δu = 0.004)
    lev = corner_contact(geom, ea + np.array([1e-4, 0.05, 0.1]))["lever"]
    assert lev[0] == pytest.approx(1.0, abs=1e-4) and lev[0] > lev[1] > lev[2]


# ---------------------------------------------------------------------------------------------- perfect pair
def _closed_form_k(ea, eb):
    """Rectangular single-pair shape: K(φ)/K̄ = [B ε_α + ⌊ε_α⌋ w + ov(φ)] / (ε_α ε_β), ε_β = B + w, where
    ov ∈ [max(0, w + d − 1), min(w, d)] (d = frac ε_α) is the part of the last w cycles with one pair more."""
    B, w = math.floor(eb), eb - math.floor(eb)
    d = ea - math.floor(ea)
    lo, hi = max(0.0, w + d - 1.0), min(w, d)
    k = lambda ov: (B * ea + math.floor(ea) * w + ov) / (ea * eb)
    return k(lo), k(hi)


@pytest.mark.parametrize("stagger", [0.0, 0.5])
def test_perfect_pair_ste_is_load_over_stiffness(seed002_pair, stagger):
    """Held pinion: x(φ) K(φ) = F exactly (K from HelixSlices.total, transverse); floating: each half takes
    F/2, x_h = F / (2 K_h) and x = (x_L + x_R)/2. The peak-to-peak from the closed-form stiffness extremes
    (independent), and mean ≈ F / K̄ to second order in the fluctuation (Jensen bound)."""
    left, right = herringbone_slices(seed002_pair, 20, stagger=stagger, shape="constant", torque=T1)
    g = left.geometry
    cb2 = math.cos(g.beta_b) ** 2
    f = T1 / g.rb1
    held = loaded_contact((left, right), T1, n_positions=128, extended_contact=False, floating=False)
    k_l, k_r = left.total(held.mesh_phase) * cb2, right.total(held.mesh_phase) * cb2
    assert np.allclose(held.approach * (k_l + k_r) / f, 1.0, rtol=1e-12)
    free = loaded_contact((left, right), T1, n_positions=128, extended_contact=False)
    assert np.allclose(free.half_approach["L"] * 2 * k_l / f, 1.0, rtol=1e-12)
    assert np.allclose(free.half_approach["R"] * 2 * k_r / f, 1.0, rtol=1e-12)
    assert np.allclose(free.approach, 0.5 * (free.half_approach["L"] + free.half_approach["R"]), rtol=1e-14)
    kbar = 2 * left.k_mean * cb2
    a = 0.5 * np.ptp(k_l + k_r) / kbar
    assert 0.0 <= held.ste_mean * kbar / f - 1.0 <= a * a / (1 - a * a) + 1e-15   # mean(1/K) ≥ 1/mean(K)
    if stagger == 0.0:   # both halves follow the closed form; the sampled phases hit both flat extremes
        lo, hi = _closed_form_k(g.eps_alpha, g.eps_beta)
        assert held.ste_peak_to_peak == pytest.approx(f / kbar * (1 / lo - 1 / hi), rel=1e-9)
        assert np.allclose(free.approach, held.approach, rtol=1e-12)
    assert np.allclose(held.unloaded, 0.0) and np.allclose(held.axial_shift, 0.0)


def test_perfect_pair_does_not_depend_on_the_slice_count(seed002_pair):
    """The strip-integral stiffness makes the unmodified STE exact for any S (extension off)."""
    x = [loaded_contact(herringbone_slices(seed002_pair, s, shape="smooth", torque=T1), T1, n_positions=16,
                        extended_contact=False).approach for s in (7, 20, 53)]
    assert np.allclose(x[0], x[1], rtol=1e-12) and np.allclose(x[0], x[2], rtol=1e-12)


def test_premature_and_extended_contact_of_unmodified_teeth(seed002_pair):
    """Under the seed torque (≈ 180 µm deflection) the window grows beyond [0, ε_α] by the corner distance
    whose rigid gap equals the approach; it adds stiffness, so the STE drops."""
    sl = herringbone_slices(seed002_pair, 20, shape="constant", torque=T1)
    g = sl[0].geometry
    on = loaded_contact(sl, T1, n_positions=32)
    off = loaded_contact(sl, T1, n_positions=32, extended_contact=False)
    lo, hi = on.contact_window
    assert lo < -0.05 and hi > g.eps_alpha + 0.05
    # at the window ends the corner gap stays below the largest approach (contact needs d > 0)
    assert corner_contact(g, np.array([lo]))["gap"][0] < on.approach.max()
    assert on.ste_mean < off.ste_mean
    assert off.contact_window[0] > -0.5 * sl[0].slice_span - 1e-12   # strips straddling A only


# ---------------------------------------------------------------------------------------------- design load
@pytest.mark.slow      # ≈ 2 s under load: outside the default suite's budget, run in CI's selection
def test_long_tip_relief_design_load_spur(spur):
    """Long linear tip relief C on both gears, constant single-pair stiffness k_p: both pairs in double
    contact share the constant total gap C, so x = F/(2 k_p) + C/2 there and F/k_p in single contact;
    p-p = |F − F_d| / (2 k_p) with the design load F_d = k_p C (Harris 1958; Smith, Gear Noise and
    Vibration, 2003, ch. 2): zero fluctuation where the single-pair deflection equals the relief."""
    sl = HelixSlices.from_pair(spur, 10, shape="constant")
    g = sl.geometry
    kp = sl.k_single * sl.n_slices
    c = 20e-6
    mods = symmetric_modifications(halves=("L",), tip_relief=c)
    fd = kp * c
    for r in (0.4, 0.8, 1.0, 1.3, 2.0):
        res = loaded_contact(sl, r * fd * g.rb1, mods, n_positions=200, extended_contact=False)
        assert res.ste_peak_to_peak == pytest.approx(abs(r - 1) * fd / (2 * kp), abs=1e-12)  # 1e-12 m: round-off
    # with corner contact allowed the minimum stays exactly at F_d (the relieved corners do not touch there)
    res = loaded_contact(sl, fd * g.rb1, mods, n_positions=200)
    assert res.ste_peak_to_peak < 1e-12 and res.contact_window[0] >= 0.0


# ---------------------------------------------------------------------------------------------- K_Hβ
def _iso_k_h_beta(f_by, c, w_m):
    r = f_by * c / w_m
    return 1 + r / 2 if r <= 2 else math.sqrt(2 * r)


@pytest.mark.parametrize("f_by", [10e-6, 60e-6])   # full contact (K ≈ 1.4) and partial contact (K ≈ 2.6)
def test_k_h_beta_spur_against_iso_closed_form(spur, f_by):
    """Spur pair: at every phase the face is a uniform Winkler bed of springs c(φ) = K(φ)/b, so the
    instantaneous K_Hβ is ISO's closed form with c(φ); full contact exactly at the slice centres, partial
    contact to the slice resolution (1/S)."""
    s = 200
    sl = HelixSlices.from_pair(spur, s, shape="constant")
    g, b = sl.geometry, sl.face_width
    torque = 400.0
    mods = [FlankModification("pinion", "L", helix_slope=f_by)]
    res = loaded_contact(sl, torque, mods, n_positions=24, extended_contact=False)
    w_m = torque / g.rb1 / b
    for i, phi in enumerate(res.mesh_phase):
        c = sl.total(phi) / b
        f = res.slice_force["L"][i]
        k_model = f.max() / f.mean()
        r = f_by * c / w_m
        if r <= 2:
            assert k_model == pytest.approx(1 + r * (1 - 1 / s) / 2, rel=1e-10)   # slice centres: F_βy (1 − 1/S)
        else:
            assert k_model == pytest.approx(_iso_k_h_beta(f_by, c, w_m), rel=2 / s)


@pytest.mark.parametrize("f_by", [100e-6, 400e-6])
def test_k_h_beta_herringbone_against_iso_closed_form(seed002_pair, f_by):
    """Seed pair: the cycle-mean face load of the time-varying helical mesh against the closed form with
    c = c_γα (ISO's mean stiffness): within 2.5 % (the contact-line pattern correlates slice stiffness and
    approach over the cycle; 1/S for the end slice)."""
    from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
    sl = herringbone_slices(seed002_pair, 40, shape="constant", torque=T1)
    g = sl[0].geometry
    mods = [FlankModification("pinion", "L", helix_slope=f_by), FlankModification("pinion", "R", helix_slope=-f_by)]
    res = loaded_contact(sl, T1, mods, n_positions=32, extended_contact=False)
    c = iso6336_stiffness(seed002_pair, torque=T1).c_gamma_alpha * 1e9   # N/(mm·µm) → N/m²
    w_m = T1 / g.rb1 / 2 / g.face_width
    ref = _iso_k_h_beta(f_by, c, w_m)
    assert 1.2 < ref < 2.5
    for h in "LR":
        assert res.k_h_beta(h) == pytest.approx(ref, rel=0.025)


# ---------------------------------------------------------------------------------------------- invariants
def test_balance_complementarity_and_mirror_symmetry(seed002_pair):
    """Torque balance and axial balance (invariants); a mirror-symmetric herringbone pair with mirrored
    modifications loads the halves as mirror images (ζ → −ζ), equally, without axial shift."""
    sl = herringbone_slices(seed002_pair, 24, shape="constant", torque=T1)
    mods = symmetric_modifications(tip_relief=60e-6, lead_crowning=25e-6, end_relief=10e-6, end_relief_length=0.03)
    mods += [FlankModification("gear", "L", helix_slope=40e-6), FlankModification("gear", "R", helix_slope=-40e-6)]
    for lam in (0.0, 0.03):
        res = loaded_contact(sl, 0.3 * T1, mods, n_positions=24, coupling_length=lam)
        fl, fr = res.slice_force["L"], res.slice_force["R"]
        pts = res.points
        torque = np.bincount(pts["phase"], weights=pts["force"] * pts["lever"]) * sl[0].geometry.rb1
        assert np.allclose(torque / (0.3 * T1), 1.0, rtol=1e-9)
        assert (pts["lever"] < 1).any()                  # corner contact beyond E takes part
        assert np.allclose(fl, fr[:, ::-1], rtol=1e-9, atol=1e-9 * fl.max())
        assert np.allclose(res.share("L"), 0.5, atol=1e-12)
        assert np.abs(res.axial_shift).max() < 1e-12
        assert np.allclose(res.half_approach["L"], res.half_approach["R"], atol=1e-15)
        assert (res.points["force"] >= 0).all()


def test_axial_float_balances_unequal_halves(seed002_pair):
    """A relief on one half only: the floating pinion shifts axially until both halves carry half the load."""
    sl = herringbone_slices(seed002_pair, 16, shape="constant", torque=T1)
    mods = [FlankModification("pinion", "L", lead_crowning=40e-6, helix_slope=30e-6)]
    res = loaded_contact(sl, T1, mods, n_positions=16)
    assert np.allclose(res.share("L"), 0.5, atol=1e-10) and np.abs(res.axial_shift).min() > 1e-6
    held = loaded_contact(sl, T1, mods, n_positions=16, floating=False)
    assert held.share("L").max() < 0.5 and np.all(held.axial_shift == 0)


def test_mounting_tilt_equals_the_flank_slope(seed002_pair):
    """An in-plane axis tilt γ of the pinion's left half (HalfDeviation, along the normal) is, along the
    transverse line of action, the lead slope −γ ζ plus a uniform gap that the axial float absorbs: the same
    slice forces as FlankModification(helix_slope = −γ b) (two independent gap implementations; on the path
    only — beyond E the corner lever ≠ 1 makes a uniform gap not quite a shift)."""
    from gearbox_mbs.geometry.deviations import HalfDeviation
    sl = herringbone_slices(seed002_pair, 16, shape="constant", torque=T1)
    gamma = math.radians(0.03)
    b = sl[0].face_width
    kw = dict(n_positions=8, extended_contact=False)
    tilt = loaded_contact(sl, T1, deviations=[HalfDeviation("pinion", "L", tilt_in_plane=gamma)], **kw)
    slope = loaded_contact(sl, T1, [FlankModification("pinion", "L", helix_slope=-gamma * b)], **kw)
    for h in "LR":
        assert np.allclose(tilt.slice_force[h], slope.slice_force[h], rtol=1e-9, atol=1e-9 * tilt.slice_force[h].max())
    assert tilt.k_h_beta("L") > 1.2


def test_unloaded_is_the_zero_load_limit(seed002_pair):
    sl = herringbone_slices(seed002_pair, 16, shape="constant", torque=T1)
    mods = symmetric_modifications(tip_relief=40e-6, profile_crowning=8e-6, lead_crowning=15e-6)
    mods += [FlankModification("pinion", "L", helix_slope=20e-6)]
    light = loaded_contact(sl, 1e-3, mods, n_positions=16)
    assert np.allclose(light.approach, light.unloaded, atol=1e-10)           # 1e-3 N·m deflects ~1e-13 m
    for h in "LR":
        assert np.allclose(light.half_approach[h], light.unloaded_half[h], atol=1e-10)


# ---------------------------------------------------------------------------------------------- coupling, convergence
def test_coupling_limits(seed002_pair):
    """λ → 0 is the uncoupled model; the unmodified pair (uniform deflection) is not changed by the coupling.
    A heavily crowned (partial) contact is: a local load is carried by more of the tooth, so the tooth is
    stiffer there — the STE drops and the contact zone narrows."""
    sl = herringbone_slices(seed002_pair, 24, shape="constant", torque=T1)
    crown = symmetric_modifications(lead_crowning=400e-6)
    kw = dict(n_positions=12, extended_contact=False)
    for mods in ((), crown):
        ref = loaded_contact(sl, T1, mods, **kw)
        tiny = loaded_contact(sl, T1, mods, coupling_length=1e-6, **kw)
        assert np.allclose(tiny.approach, ref.approach, rtol=1e-9)
        big = loaded_contact(sl, T1, mods, coupling_length=0.05, **kw)
        if mods is crown:
            wide = lambda r: int((r.mean_face_load("L") > 1e-3 * r.mean_face_load("L").max()).sum())
            assert big.ste_mean < ref.ste_mean - 5e-6 and wide(big) < wide(ref)
        else:
            assert np.allclose(big.approach, ref.approach, rtol=1e-9)
            assert np.allclose(big.slice_force["L"], ref.slice_force["L"], rtol=1e-7, atol=1e-7 * ref.slice_force["L"].max())


@pytest.mark.parametrize("share", [0.5, 0.8])
def test_coupled_misaligned_spur_against_the_continuous_solution(spur, share):
    """Single-pair contact over the whole face of a spur pair with a lead mismatch f: the two-layer model
    (local c_l in series with a shear-coupled layer c_b, G = λ² c_b, free face ends) has the closed form
    p(ζ) = c (x − f ζ/b) − c φ/(1 − φ) ℓ (f/b) sinh(ζ/ℓ)/cosh(b/(2ℓ)), ℓ = λ √(1 − φ) (independent:
    solved by hand); the discrete chain approaches it at second order in the slice width."""
    lam, f = 0.0095, 8e-6
    err = []
    for s in (100, 200):
        sl = HelixSlices.from_pair(spur, s, shape="constant")
        b = sl.face_width
        mods = [FlankModification("pinion", "L", helix_slope=f)]
        res = loaded_contact(sl, 300.0, mods, n_positions=1, start_phase=0.8, extended_contact=False,
                             coupling_length=lam, bending_share=share)   # u = 0.8: single-pair zone
        p = res.slice_force["L"][0] / sl.width
        c = sl.total(0.8) / b
        zeta, x, ell = sl.zeta, res.approach[0], lam * math.sqrt(1 - share)
        closed = (c * (x - f * zeta / b)
                  - c * share / (1 - share) * ell * (f / b) * np.sinh(zeta / ell) / np.cosh(b / (2 * ell)))
        err.append(np.abs(p - closed).max() / p.max())
        assert p[0] > 1.05 * c * (x - f * zeta[0] / b)          # the heavily loaded end takes more than uncoupled
    assert err[1] < 1e-5 and 3.5 < err[0] / err[1] < 4.5       # O(Δζ²)


def test_slice_count_convergence(seed002_pair):
    """Crowned, relieved, misaligned seed pair: STE p-p and K_Hβ converge as the slices get thinner
    (successive differences shrink by ≥ 1.5 per halving of the slice width)."""
    mods = symmetric_modifications(tip_relief=80e-6, lead_crowning=30e-6)
    mods += [FlankModification("pinion", "L", helix_slope=60e-6), FlankModification("pinion", "R", helix_slope=-60e-6)]
    vals = []
    for s in (10, 20, 40, 80):
        res = loaded_contact(herringbone_slices(seed002_pair, s, shape="constant", torque=T1), T1, mods,
                             n_positions=48)
        vals.append((res.ste_peak_to_peak, res.k_h_beta(), res.ste_mean))
    v = np.array(vals)
    d = np.abs(np.diff(v, axis=0))
    assert np.all(d[1] * 1.5 <= d[0] + 1e-9 * np.abs(v[0])) and np.all(d[2] * 1.5 <= d[1] + 1e-9 * np.abs(v[0]))
    assert d[2, 1] < 0.01 and d[2, 0] < 0.5e-6   # K_Hβ to 0.01, p-p to 0.5 µm at 40 → 80 slices


def test_k_h_alpha_and_pitch_errors(seed002_pair):
    """K_Hα = 1 for error-free gears (definition); ISO 1328 class-8 pitch deviations raise it and add
    shaft-order content to the STE of the herringbone pair."""
    sl = herringbone_slices(seed002_pair, 12, shape="constant", torque=T1)
    g = sl[0].geometry
    clean = loaded_contact(sl, T1, n_positions=8, n_cycles=g.z1)
    assert k_h_alpha(clean, clean) == pytest.approx(1.0 / clean.k_h_beta())
    dev, _ = iso1328_pitch_deviations(g, "pinion", 8, seed=3)
    mods = [FlankModification("pinion", h, pitch_deviation=dev) for h in "LR"]
    res = loaded_contact(sl, T1, mods, n_positions=8, n_cycles=g.z1)
    assert k_h_alpha(res, clean) > 1.02
    spec = np.abs(np.fft.rfft(res.approach - res.approach.mean()))
    assert spec[1] > 1e-3 * spec.max()   # 1× pinion shaft order present


def test_bad_inputs():
    sl = HelixSlices.from_pair(GearPair(HelicalGear(25, 0.005, 0.2, face_width=0.05),
                                        HelicalGear(32, 0.005, 0.2, hand=-1, face_width=0.05)), 8)
    with pytest.raises(ParameterError, match="torque"):
        loaded_contact(sl, 0.0)
    with pytest.raises(ParameterError, match="single helix cannot float"):
        loaded_contact(sl, 100.0, floating=True)
    with pytest.raises(ParameterError, match="bending_share"):
        loaded_contact(sl, 100.0, coupling_length=0.01, bending_share=1.0)
    with pytest.raises(ParameterError, match="FlankModification"):
        loaded_contact(sl, 100.0, ["tip relief"])


def test_a_modification_given_as_a_deviation_is_solved_per_tooth_pair(seed002_pair):
    # identity: the same tip relief passed as modifications or as HalfDeviation.modification (the route of the
    # dynamic model's scenarios) gives the same loaded STE — not the slice-averaged gap of the dynamics
    from gearbox_mbs.geometry.deviations import modification_deviations
    from gearbox_mbs.geometry.tooth_modifications import symmetric_modifications
    halves = herringbone_slices(seed002_pair, 10, shape="smooth", torque=T1)
    mods = symmetric_modifications(tip_relief=120e-6)
    a = loaded_contact(halves, T1, modifications=mods, n_positions=16)
    b = loaded_contact(halves, T1, deviations=modification_deviations(mods), n_positions=16)
    assert np.allclose(b.approach, a.approach, rtol=0, atol=1e-12 * np.max(np.abs(a.approach)))
    assert np.ptp(a.approach) > 0.5e-6        # the relief matters at this load (so the identity is not vacuous)
