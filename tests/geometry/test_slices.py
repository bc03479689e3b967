"""Thin-slice mesh stiffness: ISO mean, overlap-ratio identities, derivatives, spur limit, stagger."""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.involute import mesh_frame, pair_geometry, tooth_normal
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.inputs.gears import GearPair, HelicalGear, HerringboneGear

MN, BETA = 0.025, math.radians(26.0)


def seed002_pair(face_width=0.24):
    """Seed 002/003 pair: 25/32 teeth, m_n = 25 mm, β = 26°, α_n = 20°, b = 240 mm per helix."""
    p = HerringboneGear(25, MN, BETA, face_width, gap_width=0.25, hand_left=1)
    g = HerringboneGear(32, MN, BETA, face_width, gap_width=0.25, hand_left=-1)
    return GearPair(p, g)


def width_for_eps_beta(eps_beta):
    """Face width giving the overlap ratio ε_β = b sin β / (π m_n) [m]."""
    return eps_beta * math.pi * MN / math.sin(BETA)


PHI = (np.arange(2000) + 0.5) / 2000  # midpoint rule over one mesh cycle


def iso_beta_b(pair):
    return pair_geometry(pair).beta_b


@pytest.mark.parametrize("shape", ["constant", "smooth"])
@pytest.mark.parametrize("n_slices,average", [(1, True), (7, True), (40, True), (40, False)])
def test_mean_equals_iso_c_gamma_alpha_b(shape, n_slices, average):
    pair = seed002_pair()
    iso = iso6336_stiffness(pair)
    # ISO c_γα b is transverse; the slices act along the tooth normal: k_n = c_γα b / cos²β_b
    k_iso = iso.c_gamma_alpha * pair.mesh_face_width * 1e3 * 1e6 / math.cos(iso_beta_b(pair)) ** 2
    sl = HelixSlices.from_pair(pair, n_slices, shape=shape, average=average)
    # midpoint rule on a periodic continuous piecewise-smooth function: error ~1e-7 relative; the point
    # values of the rectangular shape jump (by k_s per slice), error ≤ S·jumps·k_s/N ~ 1e-4 relative
    rel = 1e-4 if (shape == "constant" and not average) else 1e-6
    assert sl.total(PHI).mean() == pytest.approx(k_iso, rel=rel)
    assert sl.fourier(4)[0] == pytest.approx(k_iso, rel=rel)
    # every slice carries 1/S of the mean
    kj = np.array([sl.stiffness(p)[0] for p in PHI[::4]]).mean(axis=0)
    assert np.allclose(kj, k_iso / n_slices, rtol=2e-3)  # 500-point rule per slice


def test_iso_ramp_plateau_is_single_pair_stiffness():
    """With the default ramp the plateau per unit width equals ISO c′ (c_γα = c′(0.75 ε_α + 0.25))."""
    pair = seed002_pair()
    sl = HelixSlices.from_pair(pair, 10, shape="smooth")
    c_prime = iso6336_stiffness(pair).c_prime * 1e9 / math.cos(iso_beta_b(pair)) ** 2  # N/(mm·µm) → N/m², normal
    assert sl.peak_single_pair_stiffness_per_width == pytest.approx(c_prime, rel=1e-12)


@pytest.mark.parametrize("n_slices", [1, 5, 24])
def test_peak_to_peak_constant_shape_matches_closed_form(n_slices):
    """Rectangular single-pair shape: the half total is k_mean/(ε_α ε_β) times the moving-window integral
    of the pair count, so p2p/k_mean = [min(w, d) − max(0, w + d − 1)] / (ε_α ε_β), w = frac ε_β,
    d = frac ε_α (hand derivation). Zero at integer ε_β, rising with the distance from it."""
    for eb in np.linspace(0.3, 3.7, 18):
        pair = seed002_pair(width_for_eps_beta(eb))
        sl = HelixSlices.from_pair(pair, n_slices, shape="constant")
        ea = sl.geometry.eps_alpha
        w, d = eb % 1.0, ea % 1.0
        expected = (min(w, d) - max(0.0, w + d - 1.0)) / (ea * eb)
        p2p = np.ptp(sl.total(np.linspace(0, 1, 8001))) / sl.k_mean
        # piecewise linear total sampled at 1/8000 cycle: extremes missed by < slope·h ≈ 1e-4
        assert p2p == pytest.approx(expected, abs=2e-4)


@pytest.mark.parametrize("shape", ["constant", "smooth"])
def test_total_constant_at_integer_overlap_ratio(shape):
    phi = np.linspace(0, 1, 1001)
    p2p = {}
    for eb in (0.6, 0.8, 0.9, 1.0, 1.1, 1.5, 2.0, 2.25, 3.0):
        sl = HelixSlices.from_pair(seed002_pair(width_for_eps_beta(eb)), 12, shape=shape)
        p2p[eb] = np.ptp(sl.total(phi)) / sl.k_mean
    for eb in (1.0, 2.0, 3.0):
        assert p2p[eb] < 1e-9  # exactly constant up to rounding
    # falls as ε_β approaches 1 from either side, and is minimal at the integers
    assert p2p[0.6] > p2p[0.8] > p2p[0.9] > p2p[1.0]
    assert p2p[1.5] > p2p[1.1] > p2p[1.0]
    assert p2p[2.25] > p2p[2.0]


def test_half_total_independent_of_slice_count():
    """The strips tile the face width exactly, so Σ_j k_j does not depend on S."""
    pair = seed002_pair()
    phi = np.linspace(0, 1, 501)
    t1 = HelixSlices.from_pair(pair, 1, shape="smooth").total(phi)
    t37 = HelixSlices.from_pair(pair, 37, shape="smooth").total(phi)
    assert np.allclose(t37, t1, rtol=1e-12, atol=0)


@pytest.mark.parametrize("shape,average", [("constant", True), ("smooth", True), ("smooth", False)])
def test_derivative_matches_finite_differences(shape, average):
    sl = HelixSlices.from_pair(seed002_pair(), 15, shape=shape, average=average)
    h = 1e-7
    for phi in (0.0137, 0.2561, 0.6093, 0.9377, 12.41):
        _, dk = sl.stiffness(phi)
        kp, _ = sl.stiffness(phi + h)
        km, _ = sl.stiffness(phi - h)
        # central difference on k ~ 2e8 N/m: rounding ~1e-16·k/h ~ 0.2 N/(m·cycle), truncation ~h²k''' tiny
        assert np.allclose(dk, (kp - km) / (2 * h), rtol=1e-6, atol=1e-6 * sl.k_mean)
    assert sl.total_derivative(0.2561) == pytest.approx(sl.stiffness(0.2561)[1].sum(), rel=1e-12)


def test_spur_slices_in_phase_and_rectangular_wave():
    pin = HelicalGear(25, MN, 0.0, hand=1, face_width=0.1)
    gear = HelicalGear(32, MN, 0.0, hand=-1, face_width=0.1)
    pair = GearPair(pin, gear)
    sl = HelixSlices.from_pair(pair, 8, shape="constant")
    ea = sl.geometry.eps_alpha
    for phi in (0.05, 0.3, 0.7):
        pj = sl.slice_phase(phi)
        assert np.all(pj == pj[0])
        k, dk = sl.stiffness(phi)
        assert np.all(k == k[0])
        # two pairs for frac φ < ε_α − 1, one pair otherwise; pair stiffness k_mean / ε_α
        n_pairs = 2 if phi < ea - 1 else 1
        assert k.sum() == pytest.approx(n_pairs * sl.k_mean / ea, rel=1e-12)
        assert np.all(dk == 0.0)


def test_helix_phase_shift_and_hand():
    pair = seed002_pair()
    geom = pair_geometry(pair)
    left, right = herringbone_slices(pair, 10, stagger=0.25)
    # the slices' s is the axial sign of the tooth normal of each half; opposite on the two halves
    n_left, n_right = tooth_normal(geom, +1), tooth_normal(geom, -1)
    assert left.hand == np.sign(n_left[2]) and right.hand == np.sign(n_right[2]) == -left.hand
    # φ_j = φ − s ζ_j tan β_b / p_bt + offset
    shift = left.zeta * math.tan(geom.beta_b) / geom.p_bt
    assert np.allclose(left.slice_phase(0.1), 0.1 - left.hand * shift, atol=1e-15)
    assert np.allclose(right.slice_phase(0.1), 0.1 + left.hand * shift + 0.25, atol=1e-15)
    # the phase span of the half is the ISO overlap ratio b sin β / (π m_n)
    assert left.eps_beta == pytest.approx(geom.eps_beta, rel=1e-12)


@pytest.mark.parametrize("drive_sign", [1, -1])
def test_contact_lines_perpendicular_to_tooth_normal(drive_sign):
    """One tooth pair sits at roll distance p_bt·(φ_j − φ) further along t at slice j, so its contact line
    in the plane of action runs along d = p_bt dφ_j/dζ t + e_z; it must lie on the flank (d ⟂ n)."""
    pair = seed002_pair()
    geom = pair_geometry(pair)
    halves = herringbone_slices(pair, 12, drive_sign=drive_sign)
    fr = mesh_frame(geom, drive_sign=drive_sign)
    for sl, hand in zip(halves, (+1, -1)):
        n = tooth_normal(geom, hand, drive_sign=drive_sign)
        ph = sl.slice_phase(0.3)
        dl_dz = geom.p_bt * (ph[-1] - ph[0]) / (sl.zeta[-1] - sl.zeta[0])
        d = dl_dz * fr["t"] + fr["e_z"]
        assert abs(d @ n) < 1e-12 * np.linalg.norm(d)


@pytest.mark.parametrize("shape", ["constant", "smooth"])
def test_half_cycle_stagger_cancels_odd_harmonics(shape):
    pair = seed002_pair()
    phi = np.linspace(0, 1, 2001)

    def gear_total(stagger):
        left, right = herringbone_slices(pair, 20, stagger=stagger, shape=shape)
        return left.total(phi) + right.total(phi), left, right

    t0, l0, r0 = gear_total(0.0)
    t5, l5, r5 = gear_total(0.5)
    assert np.ptp(t5) < 0.5 * np.ptp(t0)
    # mirror-symmetric halves have identical totals; half a cycle apart the odd harmonics cancel
    assert np.allclose(l0.total(phi), r0.total(phi), rtol=1e-12)
    _, a, b = l5.fourier(6)
    _, ar, br = r5.fourier(6)
    assert np.allclose((a + ar)[0::2], 0.0, atol=1e-9 * l5.k_mean)
    assert np.allclose((b + br)[0::2], 0.0, atol=1e-9 * l5.k_mean)
    assert np.allclose((a + ar)[1::2], 2 * a[1::2], rtol=1e-9, atol=1e-9 * l5.k_mean)


def test_fourier_matches_analytic_coefficients_constant_shape():
    """C_h = k_s f̂(h) sinc(hΔ) Σ_j exp(2πi h c_j), f̂(h) = (1 − exp(−2πi h ε_α)) / (2πi h) (hand derivation)."""
    sl = HelixSlices.from_pair(seed002_pair(), 9, shape="constant")
    ea, d = sl.geometry.eps_alpha, sl.slice_span
    c = sl.slice_phase(0.0)
    h = np.arange(1, 7)
    fh = (1 - np.exp(-2j * np.pi * h * ea)) / (2j * np.pi * h)
    ch = sl.k_single * fh * np.sinc(h * d) * np.exp(2j * np.pi * np.outer(h, c)).sum(axis=1)
    mean, a, b = sl.fourier(6)
    # FFT of 8192 samples of a piecewise-linear function: aliasing ~ k/N² relative
    assert np.allclose(a, 2 * ch.real, atol=1e-6 * sl.k_mean)
    assert np.allclose(b, -2 * ch.imag, atol=1e-6 * sl.k_mean)


def test_bad_input_raises():
    geom = pair_geometry(seed002_pair())
    with pytest.raises(ValueError, match="n_slices"):
        HelixSlices(geom, 0, 1e9)
    with pytest.raises(ValueError, match="k_mean"):
        HelixSlices(geom, 10)
    with pytest.raises(ValueError, match="shape"):
        HelixSlices(geom, 10, 1e9, shape="cai")
    with pytest.raises(ValueError, match="ramp"):
        HelixSlices(geom, 10, 1e9, ramp=geom.eps_alpha)
    with pytest.raises(ValueError, match="hand"):
        HelixSlices(geom, 10, 1e9, hand=0)
    with pytest.raises(ValueError, match="mesh_phase"):
        HelixSlices(geom, 10, 1e9).stiffness(np.zeros(3))
    spur = GearPair(HelicalGear(25, MN, 0.0, hand=1), HelicalGear(32, MN, 0.0, hand=-1))
    with pytest.raises(ValueError, match="pair"):
        herringbone_slices(spur, 10)


def test_internal_mesh_contact_lines_and_mean():
    """Planet–ring helical mesh: contact lines ⟂ tooth normal, mean = ISO k_mean = c_γα b / cos²β_b."""
    pin = HelicalGear(21, 0.004, math.radians(20.0), hand=1, face_width=0.05)
    ring = HelicalGear(81, 0.004, math.radians(20.0), hand=1, face_width=0.05, internal=True)
    pair = GearPair(pin, ring)
    sl = HelixSlices.from_pair(pair, 10)
    geom = sl.geometry
    n = tooth_normal(geom, 1)
    assert sl.hand == np.sign(n[2])
    fr = mesh_frame(geom)
    ph = sl.slice_phase(0.2)
    d = geom.p_bt * (ph[-1] - ph[0]) / (sl.zeta[-1] - sl.zeta[0]) * fr["t"] + fr["e_z"]
    assert abs(d @ n) < 1e-12
    assert sl.total(PHI).mean() == pytest.approx(iso6336_stiffness(pair).k_mean, rel=1e-6)


def test_stiffness_table_equals_pointwise_stiffness():
    sl = HelixSlices.from_pair(seed002_pair(), 7, shape="smooth")
    phases = np.linspace(-0.3, 2.2, 17)
    table = sl.stiffness_table(phases)
    assert table.shape == (17, 7)
    assert np.allclose(table, [sl.stiffness(float(p))[0] for p in phases], rtol=1e-14, atol=0)
