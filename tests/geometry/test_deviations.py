"""Deviations as per-slice gap functions: each alone against its closed form, derivatives, half isolation."""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.deviations import HalfDeviation, half_normal_backlash, slice_gap
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.inputs.gears import GearPair, HelicalGear

MN, BETA = 0.025, math.radians(26.0)
UM = 1e-6


@pytest.fixture(scope="module")
def pair(seed002_pair):
    return seed002_pair


@pytest.fixture(scope="module")
def halves(pair):
    return herringbone_slices(pair, 21, shape="smooth")


def gap(devs, half, sl, theta_p=0.3, theta_g=-0.2, phase=None, **kw):
    phase = sl.geometry.z1 * theta_p / (2 * math.pi) if phase is None else phase
    return slice_gap(devs, half, sl, phase, theta_p, theta_g, **kw)


def test_crowning_parabola(halves):
    left, _ = halves
    cc = 20 * UM
    g, d1, d2 = gap([HalfDeviation(gear="gear", half="L", crowning=cc)], "L", left)
    z, b = left.zeta, left.face_width
    assert np.allclose(g, g[::-1], atol=1e-18)  # symmetric
    assert g[10] == pytest.approx(0.0, abs=1e-18)  # centre slice (S odd) at ζ = 0
    # end slice centres at ζ = ±(b/2 − b/(2S)): C_c (1 − 1/S)², → C_c at the face ends
    assert g[0] == pytest.approx(cc * (1 - 1 / 21) ** 2, rel=1e-12)
    assert np.allclose(g, cc * (2 * z / b) ** 2, rtol=1e-12)
    assert not d1.any() and not d2.any()


def test_lead_slope_linear(halves):
    left, _ = halves
    f = 10 * UM
    g, _, _ = gap([HalfDeviation(half="L", lead_slope=f)], "L", left)
    assert np.allclose(g, -g[::-1], atol=1e-18)
    assert g[-1] == pytest.approx(0.5 * f * (1 - 1 / 21), rel=1e-12)


@pytest.mark.parametrize("gear", ["pinion", "gear"])
def test_in_plane_tilt_linear_along_face(halves, gear):
    left, right = halves
    gamma = math.radians(0.03)
    geom = left.geometry
    for sl, half in ((left, "L"), (right, "R")):
        g, _, _ = gap([HalfDeviation(gear=gear, half=half, tilt_in_plane=gamma)], half, sl)
        lin = g - g[10]  # remove the uniform part (ζ = 0 slice)
        assert np.allclose(lin, -lin[::-1], atol=1e-15)  # antisymmetric
        # the axis end at +ζ moves along t by γζ, seen along n with cos β_b; pinion closes, gear opens
        sgn = -1.0 if gear == "pinion" else 1.0
        zend = 0.5 * sl.face_width * (1 - 1 / 21)
        assert lin[-1] == pytest.approx(sgn * gamma * zend * math.cos(geom.beta_b), rel=1e-12)
        # the whole-face gap difference: γ b cos β_b (about 105 µm for the seed's 0.03° over 240 mm)
        assert abs(lin[-1] - lin[0]) * 21 / 20 == pytest.approx(gamma * sl.face_width * math.cos(geom.beta_b),
                                                                rel=1e-12)


def test_out_of_plane_tilt_uniform_axial_term(halves):
    """Lean along p = t × e_z: p ⟂ n, so no linear gap; the flank point at the base-radius offset moves
    axially by γ r_b and is seen through s sin β_b (opposite on the two halves)."""
    left, right = halves
    geom = left.geometry
    gamma = 1e-4
    for gear, rb in (("pinion", geom.rb1), ("gear", geom.rb2)):
        for sl, half in ((left, "L"), (right, "R")):
            g, _, _ = gap([HalfDeviation(gear=gear, half=half, tilt_out_of_plane=gamma)], half, sl)
            assert np.ptp(g) < 1e-18
            assert g[0] == pytest.approx(sl.hand * gamma * rb * math.sin(geom.beta_b), rel=1e-12)


def test_eccentricity_period_amplitude_and_phase(halves):
    left, _ = halves
    geom = left.geometry
    e, psi = 0.2e-3, 0.4
    dev = HalfDeviation(gear="pinion", half="L", eccentricity=e, eccentricity_phase=psi)
    th = np.linspace(0, 2 * np.pi, 721)
    g = np.array([gap([dev], "L", left, theta_p=t)[0][0] for t in th])
    # offset e rotating with the shaft, projected on n: e cos β_b (E·t = e sin(θ + ψ + α_wt), pinion closes)
    assert np.allclose(g, -e * math.cos(geom.beta_b) * np.sin(th + psi + geom.alpha_wt), rtol=0, atol=1e-15)
    assert np.max(g) == pytest.approx(e * math.cos(geom.beta_b), rel=1e-5)
    assert g[0] == pytest.approx(g[-1], abs=1e-15)  # one shaft revolution
    # on the gear it follows the gear angle and opens the flank
    devg = HalfDeviation(gear="gear", half="L", eccentricity=e)
    gg, d1, d2 = gap([devg], "L", left, theta_g=1.1)
    assert gg[0] == pytest.approx(e * math.cos(geom.beta_b) * math.sin(1.1 + geom.alpha_wt), rel=1e-12)
    assert not d1.any() and np.allclose(d2, e * math.cos(geom.beta_b) * math.cos(1.1 + geom.alpha_wt))


def test_te_series_mean_and_amplitude(halves):
    left, _ = halves
    a1, a2 = 5 * UM, 1 * UM
    dev = HalfDeviation(half="L", te_harmonics=((1, a1, 0.3), (2, a2, -1.0)))
    ph = np.arange(400) / 400
    g = np.array([gap([dev], "L", left, phase=p)[0][0] for p in ph])
    assert g.mean() == pytest.approx(0.0, abs=1e-18)
    c = np.fft.rfft(g) / len(g)
    assert 2 * abs(c[1]) == pytest.approx(a1, rel=1e-12)
    assert 2 * abs(c[2]) == pytest.approx(a2, rel=1e-12)
    assert np.angle(c[1]) == pytest.approx(0.3, abs=1e-12)


def test_profile_slope_spur_single_and_double_contact():
    spur = GearPair(HelicalGear(25, MN, 0.0, hand=1, face_width=0.1), HelicalGear(32, MN, 0.0, hand=-1, face_width=0.1))
    sl = HelixSlices.from_pair(spur, 3, shape="constant")
    ea = sl.geometry.eps_alpha
    f = 8 * UM
    dev = HalfDeviation(gear="pinion", half="L", profile_slope=f)
    # single contact (frac φ in (ε_α − 1, 1)): the one pair at u = φ
    phi = 0.5 * (ea - 1 + 1)
    g, _, _ = slice_gap([dev], "L", sl, phi, 0.0, 0.0)
    assert np.allclose(g, f * (phi / ea - 0.5), rtol=1e-12)
    # double contact: pairs at u = φ and φ + 1, equal weights → mean
    phi = 0.5 * (ea - 1)
    g, _, _ = slice_gap([dev], "L", sl, phi, 0.0, 0.0)
    assert np.allclose(g, f * ((phi + 0.5) / ea - 0.5), rtol=1e-12)
    g2, _, _ = slice_gap([HalfDeviation(gear="gear", half="L", profile_slope=f)], "L", sl, phi, 0.0, 0.0)
    assert np.allclose(g2, -g, rtol=1e-12)


def test_derivatives_match_finite_differences(halves):
    left, right = halves
    devs = [
        HalfDeviation(gear="pinion", half="R", eccentricity=0.2e-3, eccentricity_phase=1.0,
                      te_harmonics=((1, 3 * UM, 0.2), (3, 1 * UM, 0.0)), profile_slope=6 * UM, crowning=20 * UM),
        HalfDeviation(gear="gear", half="R", tilt_in_plane=5e-4, tilt_out_of_plane=-3e-4, tilt_rotating=True,
                      eccentricity=0.1e-3),
    ]
    h = 1e-7
    for tp, tg in ((0.31, -0.77), (2.05, 1.4), (-1.2, 4.0)):
        _, d1, d2 = gap(devs, "R", right, tp, tg)
        fp1 = (gap(devs, "R", right, tp + h, tg)[0] - gap(devs, "R", right, tp - h, tg)[0]) / (2 * h)
        fp2 = (gap(devs, "R", right, tp, tg + h)[0] - gap(devs, "R", right, tp, tg - h)[0]) / (2 * h)
        # gaps ~1e-4 m: central-difference rounding ~1e-20/1e-7 = 1e-13 m/rad
        assert np.allclose(d1, fp1, rtol=1e-6, atol=1e-10)
        assert np.allclose(d2, fp2, rtol=1e-6, atol=1e-10)
        assert np.abs(d2).max() > 1e-6  # the rotating terms are really exercised


def test_rotating_tilt_runs_at_shaft_period(halves):
    left, _ = halves
    dev = HalfDeviation(gear="gear", half="L", tilt_in_plane=5e-4, tilt_rotating=True)
    g0 = gap([dev], "L", left, theta_g=0.4)[0]
    g1 = gap([dev], "L", left, theta_g=0.4 + 2 * np.pi)[0]
    gh = gap([dev], "L", left, theta_g=0.4 + np.pi)[0]
    assert np.allclose(g0, g1, atol=1e-16)
    assert np.allclose(gh, -g0, atol=1e-16)  # lean reversed after half a revolution


def test_deviation_on_left_leaves_right_untouched(halves):
    left, right = halves
    dev = HalfDeviation(gear="pinion", half="L", crowning=2e-5, tilt_in_plane=1e-3, eccentricity=1e-4,
                        te_harmonics=((1, 1e-6, 0.0),), lead_slope=1e-5, profile_slope=1e-5)
    g, d1, d2 = gap([dev], "R", right)
    assert not g.any() and not d1.any() and not d2.any()
    assert np.abs(gap([dev], "L", left)[0]).max() > 1e-6


def test_back_flank_modifications_and_te(halves):
    """Flank-symmetric modifications keep their sign on the back flank; the static TE acts on the drive flank only."""
    left, _ = halves
    mods = HalfDeviation(half="L", crowning=2e-5, lead_slope=1e-5)
    te = HalfDeviation(half="L", te_harmonics=((1, 1e-6, 0.0),))
    for dev, factor in ((mods, 1.0), (te, 0.0)):
        gd = gap([dev], "L", left)[0]
        gb = gap([dev], "L", left, flank="back")[0]
        assert np.allclose(gb, factor * gd, atol=1e-18)


def _element_geometry(sl, drive_sign, angle_c=0.7):
    """The mesh element's own half-mesh geometry (gearbox_mbs.contact.mesh_force) of ``sl`` with the gear axis at
    ``angle_c`` [rad] from the pinion axis: normals n, n_b and the rows, independent of deviations.py."""
    from gearbox_mbs.contact.mesh_force import half_mesh_geometry

    geom = sl.geometry
    ec = np.array([math.cos(angle_c), math.sin(angle_c), 0.0])
    c1 = np.array([0.0, 0.0, 0.0])
    c2 = geom.center_distance * ec
    hg = half_mesh_geometry(c1, c2, drive_sign, geom.alpha_wt, geom.beta_b, sl.hand, 0.5 * geom.dw1, sl.zeta,
                            ra1=0.5 * geom.da1, ra2=0.5 * geom.da2, rb1=geom.rb1, rb2=geom.rb2,
                            r_w2=0.5 * geom.dw2, p_bt=geom.p_bt)
    return hg, ec, c1, c2


RIGID_CASES = [("pinion", 1), ("gear", 1), ("pinion", -1), ("gear", -1)]


@pytest.mark.parametrize("gear, drive_sign", RIGID_CASES)
def test_rigid_deviation_gap_is_the_flank_approach_along_each_normal(pair, gear, drive_sign):
    """Independent identity for every rigid deviation of a gear body (centre offset E, axis lean λ): the gap of
    EACH flank equals minus the clearance change of that flank when the perfect gear is moved by the same rigid
    motion, measured along that flank's own normal from the mesh element's geometry (n, and n_b with the
    centre-line component of the line of action reversed) at that flank's contact point (drive: mid-path point
    P + ½(s_start + s_end) t; back: its mirror image at the centre line). Clearances as in the element:
    drive g − x, back x_b + 2 b_n + g_back, x = n·(Δ_1 − Δ_2), x_b = n_b·(Δ_1 − Δ_2) for flank-point
    displacements Δ_i. Exact (linear in the deviation): tolerance 1e-17 m on gaps of ~1e-5 m."""
    from gearbox_mbs.geometry.deviations import slice_gap_flanks

    left, right = herringbone_slices(pair, 7, shape="smooth", drive_sign=drive_sign)
    for sl, half in ((left, "L"), (right, "R")):
        hg, ec, c1, c2 = _element_geometry(sl, drive_sign)
        n, nb = hg.normal, hg.normal_back
        ez = np.array([0.0, 0.0, 1.0])
        et = np.cross(ez, ec)
        t = np.array([n[0], n[1], 0.0]) / math.hypot(n[0], n[1])
        tb = np.array([nb[0], nb[1], 0.0]) / math.hypot(nb[0], nb[1])
        P = c1 + 0.5 * sl.geometry.dw1 * ec
        m = 0.5 * (hg.s_start + hg.s_end)
        # drive: mid-path point; back: its mirror at the centre line (the e_t component reversed)
        pt = {"drive": P + m * t, "back": (P + m * t) - 2 * float((P + m * t - c1) @ et) * et}
        assert np.allclose(pt["back"] - P, -m * tb, atol=1e-15)           # on the back line of action
        centre = c1 if gear == "pinion" else c2
        sgn = 1.0 if gear == "pinion" else -1.0                            # body 1 or body 2 of the element
        p_out = np.cross(t, ez)
        th_p, th_g = 0.37, -1.2
        theta = th_p if gear == "pinion" else th_g
        for kw in (dict(eccentricity=3e-5, eccentricity_phase=0.9), dict(tilt_in_plane=4e-5),
                   dict(tilt_out_of_plane=-6e-5), dict(tilt_in_plane=2e-5, tilt_out_of_plane=3e-5, tilt_rotating=True)):
            dev = HalfDeviation(gear=gear, half=half, **kw)
            if "eccentricity" in kw:
                a = theta + kw["eccentricity_phase"]
                E = kw["eccentricity"] * (math.cos(a) * ec + math.sin(a) * et)
                disp = {f: np.tile(E, (sl.n_slices, 1)) for f in pt}
            else:
                lam = kw.get("tilt_in_plane", 0.0) * t + kw.get("tilt_out_of_plane", 0.0) * p_out
                if kw.get("tilt_rotating"):
                    lam = np.array([math.cos(theta) * lam[0] - math.sin(theta) * lam[1],
                                    math.sin(theta) * lam[0] + math.cos(theta) * lam[1], 0.0])
                omega = np.cross(ez, lam)                                   # small rotation: axis e_z → e_z + λ
                disp = {f: np.cross(omega, (pt[f] - centre)[None, :] + sl.zeta[:, None] * ez) for f in pt}
            # clearance change of a rigid motion of this body: drive −x = −sgn n·Δ, back +x_b = sgn n_b·Δ
            exp_d = -sgn * (disp["drive"] @ n)
            exp_b = sgn * (disp["back"] @ nb)
            phase = drive_sign * sl.geometry.z1 * th_p / (2 * math.pi)
            g, _, _, gb, _, _ = slice_gap_flanks([dev], half, sl, phase, th_p, th_g, drive_sign)
            np.testing.assert_allclose(g, exp_d, rtol=0, atol=1e-17)
            np.testing.assert_allclose(gb, exp_b, rtol=0, atol=1e-17)
            if "eccentricity" in kw:
                # the old rule g_back = −g misses 2 cos β_b sin α_wt (E·e_c) (pinion; gear: opposite sign)
                geom = sl.geometry
                np.testing.assert_allclose(gb + g, -sgn * 2 * math.cos(geom.beta_b) * math.sin(geom.alpha_wt) * (E @ ec),
                                           rtol=0, atol=1e-17)


@pytest.mark.slow      # ≈ 35 s under load: outside the default suite's budget, run in CI's selection
@pytest.mark.parametrize("gear, drive_sign", RIGID_CASES)
def test_moving_the_gear_back_cancels_the_gap_on_both_flanks(pair, gear, drive_sign):
    """In the mesh element (SlicedHalfMesh fed with the deviations' gaps, numpy path and numba kernel): moving
    the eccentric gear's node by −E makes both flanks exactly as for perfect gears — drive δ = B·w − g = 0 and
    back δ_b = B_b·w + g_back = 0 on every slice (before the fix, the back flank kept 2 cos β_b sin α_wt (E·e_c),
    up to 20 µm here). Rotating a leaned gear back by −λ cancels the ζ-linear part of both flanks exactly; the
    element's rows sit at the pitch point while the gaps use the mid-path contact point, which leaves the
    uniform lever m (ω × Δr)·n of that offset (computed here from the geometry) and nothing else. 1e-17 m."""
    from gearbox_mbs.geometry.deviations import slice_gap_flanks
    from gearbox_mbs.contact.mesh_force import SlicedHalfMesh, TabulatedStiffness

    left, _ = herringbone_slices(pair, 7, shape="smooth", drive_sign=drive_sign)
    sl, half = left, "L"
    hg, ec, c1, c2 = _element_geometry(sl, drive_sign, angle_c=0.0)
    S = sl.n_slices
    ez = np.array([0.0, 0.0, 1.0])
    et = np.cross(ez, ec)
    sgn = 1.0 if gear == "pinion" else -1.0
    o = 0 if gear == "pinion" else 6
    p_ref = np.array([1.0, 0.0, 0.0, 0.0])
    th_p, th_g = 0.6, 2.3
    dphase = drive_sign * sl.geometry.z1 / (2 * math.pi)
    e, psi = 1e-4, 0.25
    dev = HalfDeviation(gear=gear, half=half, eccentricity=e, eccentricity_phase=psi)
    theta = th_p if gear == "pinion" else th_g
    a = theta + psi
    E = e * (math.cos(a) * ec + math.sin(a) * et)
    gapf = (lambda p1, p2: slice_gap_flanks([dev], half, sl, p1 * dphase, p1, p2, drive_sign))
    g, _, _, gb, _, _ = gapf(th_p, th_g)
    w = np.zeros(12)
    w[o:o + 3] = -E
    el = SlicedHalfMesh(hg, TabulatedStiffness(np.full((2, S), 1e8), dphase), gapf, p_ref, p_ref,
                        lambda t: (th_p, th_g, 0.0, 0.0), half_backlash=1e-4)
    np.testing.assert_allclose(el.B @ w - g, 0.0, rtol=0, atol=1e-17)
    np.testing.assert_allclose(el.Bb @ w + gb, 0.0, rtol=0, atol=1e-17)
    old_residual = el.Bb @ w - g                      # with g_back = −g
    np.testing.assert_allclose(old_residual, sgn * 2 * math.cos(sl.geometry.beta_b) * math.sin(sl.geometry.alpha_wt)
                               * float(E @ ec), rtol=1e-12)    # the colleague's measurement, ≈ 10 µm here
    # the same through the element's force law (both paths): node translated back → no force at any slice
    q = np.zeros(14)
    q[7 * (o // 6):7 * (o // 6) + 3] = -E
    for i, th in enumerate((th_p, th_g)):           # nodes at the nominal spin angles (no spin deviation)
        q[7 * i + 3:7 * i + 7] = np.array([math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)]) - p_ref
    for compiled in (False, True):
        law = SlicedHalfMesh(hg, TabulatedStiffness(np.full((2, S), 1e8), dphase), gapf, p_ref, p_ref,
                             lambda t: (th_p, th_g, 0.0, 0.0), half_backlash=0.0, compiled=compiled)
        # zero backlash: a 1 nm approach would load either flank; at −E both clearances are 0 → F = 0
        np.testing.assert_allclose(law.force(0.0, q, np.zeros(14)), 0.0, atol=1e-6)

    # lean rotated back
    t = np.array([hg.normal[0], hg.normal[1], 0.0]) / math.hypot(hg.normal[0], hg.normal[1])
    tb = np.array([hg.normal_back[0], hg.normal_back[1], 0.0]) / math.hypot(hg.normal_back[0], hg.normal_back[1])
    m = 0.5 * (hg.s_start + hg.s_end)
    lam = 3e-5 * t + 2e-5 * np.cross(t, ez)
    omega = np.cross(ez, lam)
    devt = HalfDeviation(gear=gear, half=half, tilt_in_plane=3e-5, tilt_out_of_plane=2e-5)
    g, _, _, gb, _, _ = slice_gap_flanks([devt], half, sl, th_p * dphase, th_p, th_g, drive_sign)
    w = np.zeros(12)
    w[o + 3:o + 5] = -omega[:2]
    # residual = lever of the contact point offset from the pitch point (drive +m t, back −m t_b) along each normal
    exp_d = sgn * float(np.cross(omega, m * t) @ hg.normal)
    exp_b = sgn * float(np.cross(omega, -m * tb) @ hg.normal_back)
    np.testing.assert_allclose(el.B @ w - g, exp_d, rtol=0, atol=1e-17)
    np.testing.assert_allclose(el.Bb @ w + gb, exp_b, rtol=0, atol=1e-17)
    assert np.ptp(g) > 1e-6 and np.ptp(gb) > 1e-6         # the ζ-linear parts that cancel are real (µm)


def test_both_flanks_at_once_equal_the_single_flank_gaps(halves):
    """slice_gap_flanks (each deviation evaluated once) against slice_gap per flank, every kind of deviation
    on both gears; equal to rounding (1e-12 relative, gaps ~1e-4 m)."""
    from gearbox_mbs.geometry.deviations import slice_gap_flanks

    _, right = halves
    devs = [HalfDeviation(gear="pinion", half="R", eccentricity=0.2e-3, te_harmonics=((1, 3 * UM, 0.2),),
                          profile_slope=6 * UM, crowning=20 * UM, lead_slope=5 * UM),
            HalfDeviation(gear="gear", half="R", tilt_in_plane=5e-4, tilt_out_of_plane=-3e-4, tilt_rotating=True),
            HalfDeviation(gear="gear", half="R", tilt_in_plane=2e-4, eccentricity=0.1e-3, eccentricity_phase=0.5)]
    for tp, tg, ds in ((0.31, -0.77, 1), (2.05, 1.4, -1)):
        phase = ds * right.geometry.z1 * tp / (2 * math.pi)
        both = slice_gap_flanks(devs, "R", right, phase, tp, tg, drive_sign=ds)
        one = (slice_gap(devs, "R", right, phase, tp, tg, drive_sign=ds, flank="drive")
               + slice_gap(devs, "R", right, phase, tp, tg, drive_sign=ds, flank="back"))
        for a, b in zip(both, one):
            assert np.allclose(a, b, rtol=1e-12, atol=1e-18)
        assert np.abs(both[0] - both[3]).max() > 1e-6     # the flanks really differ (rigid part, TE)


@pytest.mark.parametrize("with_phase_parts", [False, True])
def test_many_states_at_once_equal_one_state_at_a_time(halves, with_phase_parts):
    """slice_gap_flanks_many (the mounting deviations for all states in one pass) against slice_gap_flanks per
    state: tilt, eccentricity and crowning on both gears (the tolerance study's kinds), and with a static TE and a
    profile slope (evaluated state by state); equal to rounding."""
    from gearbox_mbs.geometry.deviations import slice_gap_flanks, slice_gap_flanks_many

    left, _ = halves
    devs = [HalfDeviation(gear="gear", half="L", tilt_in_plane=5e-4, tilt_out_of_plane=-2e-4, tilt_rotating=True,
                          eccentricity=0.2e-3, eccentricity_phase=0.4),
            HalfDeviation(gear="pinion", half="L", crowning=20 * UM, eccentricity=0.1e-3),
            HalfDeviation(gear="pinion", half="R", tilt_in_plane=1e-3)]          # another half: ignored
    if with_phase_parts:
        devs.append(HalfDeviation(gear="pinion", half="L", te_harmonics=((1, 3 * UM, 0.2),), profile_slope=6 * UM))
    rng = np.random.default_rng(5)
    tp, tg = rng.uniform(-7, 7, 9), rng.uniform(-7, 7, 9)
    phase = -left.geometry.z1 * tp / (2 * math.pi)
    many = slice_gap_flanks_many(devs, "L", left, phase, tp, tg, drive_sign=-1)
    for m in range(tp.size):
        one = slice_gap_flanks(devs, "L", left, phase[m], tp[m], tg[m], drive_sign=-1)
        for a, b in zip(many, one):
            assert np.allclose(a[m], b, rtol=1e-12, atol=1e-18)
    assert np.ptp(many[0], axis=0).max() > 1e-6           # the gaps really change from state to state


def test_half_normal_backlash_from_rotation_freedom(pair, halves):
    """Pinion free rotation Δθ = j_t / r_w1; the normal approach of a rotation is r_b1 cos β_b Δθ, so
    2 b_n = j_t r_b1 cos β_b / r_w1 (an independent route to j_t cos α_wt cos β_b)."""
    geom = halves[0].geometry
    jt = 0.4e-3
    bn = half_normal_backlash(geom, jt)
    assert 2 * bn == pytest.approx(jt / (0.5 * geom.dw1) * geom.rb1 * math.cos(geom.beta_b), rel=1e-12)
    with pytest.raises(ValueError, match="backlash_transverse"):
        half_normal_backlash(geom, -1e-4)


def test_bad_input_raises(halves):
    for kw, field in (({"gear": "ring"}, "gear"), ({"half": "M"}, "half"), ({"crowning": 1.0}, "crowning"),
                      ({"eccentricity": -1e-3}, "eccentricity"), ({"te_harmonics": ((0, 1e-6, 0.0),)}, "order"),
                      ({"te_harmonics": ((1, 1e-6),)}, "te_harmonics"), ({"tilt_in_plane": 0.5}, "tilt_in_plane"),
                      ({"tilt_rotating": 1}, "tilt_rotating")):
        with pytest.raises(ValueError, match=field):
            HalfDeviation(**kw)
    with pytest.raises(ValueError, match="flank"):
        slice_gap([], "L", halves[0], 0.0, 0.0, 0.0, flank="both")


def test_fast_path_matches_reference_helpers(halves):
    """slice_gap (cached cos/sin coefficients) against the direct vector helpers."""
    from gearbox_mbs.geometry.deviations import eccentricity_gap, te_gap, tilt_gap

    _, right = halves
    dev = HalfDeviation(gear="gear", half="R", tilt_in_plane=4e-4, tilt_out_of_plane=-2e-4, tilt_rotating=True,
                        eccentricity=0.15e-3, eccentricity_phase=0.7, te_harmonics=((2, 2e-6, 0.4),))
    for tg, phase in ((0.3, 0.1), (2.9, 0.77)):
        g, d1, d2 = slice_gap([dev], "R", right, phase, 0.0, tg)
        gt, dgt = tilt_gap(dev, right, tg)
        ge, dge = eccentricity_gap(dev, right, tg)
        gte, dgte = te_gap(dev, right, phase)
        assert np.allclose(g, gt + ge + gte, rtol=1e-12, atol=1e-18)
        assert np.allclose(d2, dgt + dge, rtol=1e-12, atol=1e-18)
        assert np.allclose(d1, dgte * right.geometry.z1 / (2 * np.pi), rtol=1e-12, atol=1e-18)
        # back flank: the helpers along n_b (static TE absent there)
        gb, _, d2b = slice_gap([dev], "R", right, phase, 0.0, tg, flank="back")
        gtb, dgtb = tilt_gap(dev, right, tg, flank="back")
        geb, dgeb = eccentricity_gap(dev, right, tg, flank="back")
        assert np.allclose(gb, gtb + geb, rtol=1e-12, atol=1e-18)
        assert np.allclose(d2b, dgtb + dgeb, rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("gear", ["pinion", "gear"])
def test_tilt_gap_against_finite_rotation(halves, gear):
    """Independent route: rotate the slice contact points of the half (from its own centre) by the exact
    rotation that leans the axis by λ (Rodrigues), project the displacement on the tooth normal; the
    linearised gap must agree to O(γ²)."""
    from gearbox_mbs.geometry.involute import mesh_frame, tooth_normal

    left, _ = halves
    geom = left.geometry
    fr = mesh_frame(geom)
    t, ez, ec = fr["t"], fr["e_z"], fr["e_c"]
    n = math.cos(geom.beta_b) * t + left.hand * math.sin(geom.beta_b) * ez
    assert np.allclose(n, tooth_normal(geom, +1))  # the left half of the fixture
    p = np.cross(t, ez)
    # mid-path contact point; gear centre at a e_c
    c = 0.5 * geom.dw1 * ec + 0.5 * (geom.g_a - geom.g_f) * t
    centre = np.zeros(3) if gear == "pinion" else geom.center_distance * ec
    for g_in, g_out in ((1e-4, 0.0), (0.0, 1e-4), (-7e-5, 5e-5)):
        lam = g_in * t + g_out * p
        omega = np.cross(ez, lam)  # axis e_z → e_z + λ
        th = np.linalg.norm(omega)
        kx = omega / th
        kmat = np.array([[0, -kx[2], kx[1]], [kx[2], 0, -kx[0]], [-kx[1], kx[0], 0]])
        rot = np.eye(3) + math.sin(th) * kmat + (1 - math.cos(th)) * kmat @ kmat
        pts = c[None, :] - centre + left.zeta[:, None] * ez
        disp = pts @ rot.T - pts
        expected = (-1.0 if gear == "pinion" else 1.0) * (disp @ n)
        g, _, _ = gap([HalfDeviation(gear=gear, half="L", tilt_in_plane=g_in, tilt_out_of_plane=g_out)], "L", left)
        # second-order terms: γ² · |r| ≈ 1e-8 · 0.8 m
        assert np.allclose(g, expected, rtol=0, atol=2e-8)


def test_derivatives_with_clockwise_drive(pair):
    """Drive −1: φ = −z1 θ_pinion / (2π) grows with time; dg/dθ_pinion carries dφ/dθ = −z1/(2π)."""
    _, right = herringbone_slices(pair, 9, shape="smooth", drive_sign=-1)
    dev = [HalfDeviation(gear="pinion", half="R", te_harmonics=((1, 3e-6, 0.2),), profile_slope=5e-6,
                         eccentricity=1e-4)]
    z1 = right.geometry.z1

    def g_of(tp):
        return slice_gap(dev, "R", right, -z1 * tp / (2 * np.pi), tp, 0.0, drive_sign=-1)

    h = 1e-7
    for tp in (0.11, 1.7):
        _, d1, _ = g_of(tp)
        assert np.allclose(d1, (g_of(tp + h)[0] - g_of(tp - h)[0]) / (2 * h), rtol=1e-6, atol=1e-10)
