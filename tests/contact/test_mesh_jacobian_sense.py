"""Analytic Jacobian of the half-mesh force law vs central finite differences of the force, for both drive
senses (pinion counter-clockwise and clockwise about +z), both flanks, perfect gears and gears with angle-
dependent deviations (static TE, profile slope, eccentricities of both gears, tilts): the gap derivatives
enter the Jacobian with the sign of the drive sense (mesh phase φ = d z1 θ1 / 2π grows with time).

The half-mesh is assembled from the geometry exactly as :func:`gearbox_mbs.mbs.builder.build_model` does
(signed mesh-phase rate, mirrored line of action, slice hand from the drive sense), without Exudyn.
"""

import math

import numpy as np
import pytest

from gearbox_mbs.geometry.deviations import HalfDeviation, half_normal_backlash, slice_gap_flanks
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.slices import HelixSlices, normal_sign
from gearbox_mbs.contact.mesh_force import SlicedHalfMesh, TabulatedStiffness, half_mesh_geometry
# the builder's shaft-node reference orientation (local x → global z) and node coordinates [u, Δp] for
# R = R_tilt R_z(spin) R_ref, and the central-difference Jacobians, shared with the force-law tests
from helpers import P_REF, fd_jacobians
from helpers import q_from as q_node

OMEGA = 62.8          # pinion speed magnitude [rad/s] (600 r/min)
S = 5                 # slices per half


def deviations(half):
    """Angle-dependent deviations on both gears of one half (amplitudes of a few µm, gaps ≪ deflections)."""
    return (HalfDeviation(gear="pinion", half=half, te_harmonics=((1, 4e-6, 0.3), (2, 2e-6, -1.1)),
                          profile_slope=5e-6, eccentricity=6e-6, eccentricity_phase=0.4, crowning=3e-6),
            HalfDeviation(gear="gear", half=half, eccentricity=8e-6, eccentricity_phase=-2.0,
                          tilt_in_plane=2e-5, tilt_rotating=True))


def half_mesh(pair, drive_sign, half="L", devs=True, damping=0.0, mu=0.0):
    """One half-mesh as the builder makes it: pinion at the origin, gear on +x, pinion spin = drive_sign Ω."""
    geom = pair_geometry(pair)
    z1, z2 = pair.pinion.teeth, pair.gear.teeth
    hand_left = pair.pinion.hand_left
    h1 = hand_left if half == "L" else -hand_left
    s = normal_sign(geom, h1, drive_sign)
    k_half = iso6336_stiffness(pair, geometry=geom).k_mean
    slices = HelixSlices(geom, S, k_half, s, 0.0 if half == "L" else 0.25, "smooth")
    dphase = drive_sign * z1 / (2 * math.pi)
    stiffness = TabulatedStiffness.from_function(slices.stiffness_table, S, dphase)
    hd = deviations(half) if devs else ()
    gap = (lambda p1, p2: slice_gap_flanks(hd, half, slices, p1 * dphase, p1, p2, drive_sign)) if devs else None
    zc = -0.3 if half == "L" else 0.3
    hg = half_mesh_geometry([0, 0, zc], [geom.center_distance, 0, zc], drive_sign, geom.alpha_wt, geom.beta_b, s,
                            0.5 * geom.dw1, slices.zeta, ra1=0.5 * geom.da1, ra2=0.5 * geom.da2, rb1=geom.rb1,
                            rb2=geom.rb2, r_w2=0.5 * geom.dw2, p_bt=geom.p_bt, phase=slices.slice_phase(0.0),
                            teeth1=drive_sign * z1)
    om1, om2 = drive_sign * OMEGA, -drive_sign * OMEGA * z1 / z2

    def nominal(t):
        return om1 * t, om2 * t, om1, om2

    law = SlicedHalfMesh(hg, stiffness, gap, P_REF, P_REF, nominal, damping_ratio_coef=damping,
                         half_backlash=half_normal_backlash(geom, 0.6e-3), mu=mu, s_eps=1e-3,
                         spin_sign=float(drive_sign))
    return law, geom


def contact_state(law, geom, flank, t, rng):
    """Coordinates with every slice pressed on ``flank`` (≈ 40 µm rigid approach, more than the gaps) (pinion turned forward along its drive
    sense for the drive flank, backwards through the backlash for the back flank) plus small random
    translations and tilts."""
    pn1, pn2, _, _ = law.nominal(t)
    lever = law.B[0, 5]                  # ∂δ/∂ε1 = ±r_b1 cos β_b (sign of the drive sense)
    target = 40e-6 if flank == "drive" else -(2 * law.half_backlash + 40e-6)
    e1 = target / lever
    q = np.r_[q_node(rng.normal(0, 3e-7, 3), *rng.normal(0, 2e-6, 2), pn1 + e1),
              q_node(rng.normal(0, 3e-7, 3), *rng.normal(0, 2e-6, 2), pn2)]
    qt = rng.normal(0, 1e-4, 14)
    return q, qt


CASES = [(d, f, dv) for d in (1, -1) for f in ("drive", "back") for dv in (False, True)]


@pytest.mark.parametrize("drive_sign,flank,devs", CASES)
def test_stiffness_jacobian_matches_finite_differences(seed002_pair, drive_sign, flank, devs):
    """∂(−Q)/∂q (no mesh damping: the only neglected term, c k ω d²g/dφ², is then absent) against central
    differences. A wrong sign of dg/dφ in the spin columns would be an error 2 |dg/dφ1| / (r_b1 cos β_b)
    ≈ 2e-3 of the spin entries here; measured agreement ≤ 7.3e-8 of the largest entry (central differences,
    h = 1e-9, on entries ~1e9 N/m)."""
    law, geom = half_mesh(seed002_pair, drive_sign, "R" if devs else "L", devs=devs, mu=0.1 if flank == "drive" else 0.0)
    rng = np.random.default_rng(11 + drive_sign)
    t = 0.0137
    q, qt = contact_state(law, geom, flank, t, rng)
    w, w_t, _, phis, om, _ = law.small_motion(q, qt, t)
    st = law.slices(w, w_t, phis, om)
    assert st["drive" if flank == "drive" else "back"].all()
    if devs:
        # the deviations really turn with the angles: |dg/dφ1| well above the FD resolution
        assert np.abs(st["dg1"]).max() > 1e-4 * abs(law.B[0, 5])
    J = law.jacobian(t, q, qt, 1.0, 0.0)
    Jfd, _ = fd_jacobians(law, t, q, qt)
    err = np.abs(J - Jfd)
    assert err.max() < 1e-5 * np.abs(Jfd).max()
    # column-wise too (the spin columns of the Euler parameters carry the gap derivative)
    col = np.abs(Jfd).max(axis=0)
    assert np.all(err.max(axis=0) < 1e-5 * col + 1e-3)


@pytest.mark.parametrize("drive_sign,flank,devs", CASES)
def test_damping_jacobian_matches_finite_differences(seed002_pair, drive_sign, flank, devs):
    """∂(−Q)/∂q_t with mesh damping c = 2e-6 s · k (the velocity enters linearly: exact up to round-off,
    measured ≤ 5e-9 of the largest entry), and ∂(−Q)/∂q with damping, where the one neglected term
    c k ω d²g/dφ² (gap curvature × nominal speed) adds ≈ 1e-7 of the largest entry here (measured 1.4e-7 with
    deviations, ≤ 7e-8 without); the band 1e-5 stays far below a sign error of dg/dφ (≈ 2e-3)."""
    law, geom = half_mesh(seed002_pair, drive_sign, "L", devs=devs, damping=2e-6)
    rng = np.random.default_rng(5 - drive_sign)
    t = 0.0091
    q, qt = contact_state(law, geom, flank, t, rng)
    Jt = law.jacobian(t, q, qt, 0.0, 1.0)
    Jq = law.jacobian(t, q, qt, 1.0, 0.0)
    Jqfd, Jtfd = fd_jacobians(law, t, q, qt)
    assert np.abs(Jt - Jtfd).max() < 1e-6 * np.abs(Jtfd).max()
    assert np.abs(Jq - Jqfd).max() < 1e-5 * np.abs(Jqfd).max()


@pytest.mark.slow        # compiles the numba kernel on the first run (≈ 15 s CPU, cached afterwards)
@pytest.mark.parametrize("drive_sign,flank", [(1, "drive"), (-1, "drive"), (-1, "back")])
def test_compiled_kernel_equals_numpy_path_both_senses(seed002_pair, drive_sign, flank):
    """The numba kernel gives the numpy fast path's force and Jacobian for either drive sense (deviations on)."""
    a, geom = half_mesh(seed002_pair, drive_sign, "R", devs=True, damping=2e-6, mu=0.1)
    b, _ = half_mesh(seed002_pair, drive_sign, "R", devs=True, damping=2e-6, mu=0.1)
    b.compiled = True
    rng = np.random.default_rng(2)
    t = 0.0043
    q, qt = contact_state(a, geom, flank, t, rng)
    np.testing.assert_allclose(b.force(t, q, qt), a.force(t, q, qt), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(b.jacobian(t, q, qt, 0.6, 0.4), a.jacobian(t, q, qt, 0.6, 0.4), rtol=1e-9, atol=1e-3)
