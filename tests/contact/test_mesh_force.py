"""Sliced half-mesh force law (pure numpy): Jacobian, static identities, backlash, damping, friction."""

import numpy as np
import pytest

from gearbox_mbs.contact.mesh_force import SlicedHalfMesh, TabulatedStiffness, half_mesh_geometry, reference_map, tilt_spin
from helpers import A, ALPHA_T, BETA_B, MN, P_BT, P_REF, R1, R2, RB1, RB2, Z1, Z2, fd_jacobians, q_from

S = 7
ZETA = np.linspace(-0.12, 0.12, S)
def geometry(hand=+1):
    return half_mesh_geometry([0, 0, 0.245], [A, 0, 0.245], +1, ALPHA_T, BETA_B, hand, R1, ZETA,
                              ra1=R1 + MN, ra2=R2 + MN, rb1=RB1, rb2=RB2, p_bt=P_BT,
                              phase=ZETA * np.tan(BETA_B) / P_BT, teeth1=Z1)


OMEGA1 = 62.8


def nominal(t):
    return OMEGA1 * t, -OMEGA1 * t * Z1 / Z2, OMEGA1, -OMEGA1 * Z1 / Z2


def k_var(phi1):
    ph = Z1 * phi1 + 2 * np.pi * ZETA * np.tan(BETA_B) / P_BT
    return 1e9 * (1 + 0.2 * np.cos(ph)), -1e9 * 0.2 * Z1 * np.sin(ph)


def gap_lin(phi1, phi2):
    return 1e-6 * ZETA / 0.12 + 2e-6 * phi1 / 10, np.full(S, 2e-7), np.full(S, -1e-7)


def element(**kw):
    opts = dict(geometry=geometry(), stiffness=k_var, gap=gap_lin, p_ref1=P_REF, p_ref2=P_REF, nominal=nominal,
                damping_ratio_coef=2e-6, half_backlash=2e-4, mu=0.15, s_eps=2e-3)
    opts.update(kw)
    return SlicedHalfMesh(**opts)


def test_tilt_spin_recovers_composed_rotation():
    # R' = R_tilt R_z(φ): tilts and spin are returned exactly for pure tilt/spin, to O(θ²) combined
    for tx, ty, phi in [(0.0, 0.0, 2.5), (1e-3, 0, 0), (0, -2e-3, 0), (1e-3, -5e-4, -1.2)]:
        q = q_from(np.zeros(3), tx, ty, phi)
        a = reference_map(P_REF) @ (P_REF + q[3:])
        gx, gy, gphi, _ = tilt_spin(a)
        # the tilt is the axis-direction component sin θ: O(θ³/6) ≈ 1.3e-9 rad at 2 mrad
        assert gx == pytest.approx(tx, abs=1e-8) and gy == pytest.approx(ty, abs=1e-8)
        assert gphi == pytest.approx(phi, abs=1e-6)


def state(rng, t, e1, e2):
    q = np.r_[q_from(rng.normal(0, 2e-6, 3), *rng.normal(0, 2e-5, 2), nominal(t)[0] + e1),
              q_from(rng.normal(0, 2e-6, 3), *rng.normal(0, 2e-5, 2), nominal(t)[1] + e2)]
    qt = rng.normal(0, 1e-3, 14)
    return q, qt


@pytest.mark.parametrize("e1", [3e-5, -2e-3])   # drive-flank contact / back-flank contact
def test_jacobian_matches_finite_differences(e1):
    rng = np.random.default_rng(1)
    el = element()
    t = 0.0123
    q, qt = state(rng, t, e1, 0.0)
    J = el.jacobian(t, q, qt, 1.0, 0.0)
    Jt = el.jacobian(t, q, qt, 0.0, 1.0)
    Jfd, Jtfd = fd_jacobians(el, t, q, qt)
    st = el.slices(*[el.small_motion(q, qt, t)[i] for i in (0, 1, 3, 4)])
    assert (st["drive"].any() or st["back"].any())
    # tolerance: 1e-5 of the largest entry (central differences on N/m ~1e9-1e10 entries)
    assert np.max(np.abs(J - Jfd)) < 1e-5 * np.max(np.abs(J))
    assert np.max(np.abs(Jt - Jtfd)) < 1e-5 * np.max(np.abs(Jt))


def test_static_sum_identity_and_moment_balance():
    el = element(gap=None, mu=0.0, damping_ratio_coef=0.0, stiffness=lambda p: (np.full(S, 1e9), np.zeros(S)))
    e1 = 2e-5   # pure torsional wind-up: every slice compressed by rb1 cos βb e1
    q = np.r_[q_from(np.zeros(3), 0, 0, e1), q_from(np.zeros(3), 0, 0, 0.0)]
    w, w_t, Amap, phis, om, _ = el.small_motion(q, np.zeros(14), 0.0)
    st = el.slices(w, w_t, phis, om)
    Ftot = st["F"].sum()
    assert Ftot == pytest.approx(S * 1e9 * RB1 * np.cos(BETA_B) * e1, rel=1e-6)
    Qw = el._qw(st, phis)
    # torques on the gears: T1 = −rb1 cos βb ΣF (resisting), T2 = −rb2 cos βb ΣF (about +z)
    assert Qw[5] == pytest.approx(-RB1 * np.cos(BETA_B) * Ftot, rel=1e-9)
    assert Qw[11] == pytest.approx(-RB2 * np.cos(BETA_B) * Ftot, rel=1e-9)
    # force on gear 2: magnitude ΣF, axial/transverse = tan βb, separating radial = tan α_wt × tangential
    f2 = Qw[6:9]
    assert np.linalg.norm(f2) == pytest.approx(Ftot, rel=1e-12)
    assert abs(f2[2]) / np.hypot(f2[0], f2[1]) == pytest.approx(np.tan(BETA_B), rel=1e-12)
    assert f2[0] / f2[1] == pytest.approx(np.tan(ALPHA_T), rel=1e-12)
    # action = reaction and total moment about the origin zero (internal force pair)
    c1, c2 = np.array([0, 0, 0.245]), np.array([A, 0, 0.245])
    np.testing.assert_allclose(Qw[0:3] + Qw[6:9], 0, atol=1e-9 * Ftot)
    M = Qw[3:6] + Qw[9:12] + np.cross(c1, Qw[0:3]) + np.cross(c2, Qw[6:9])
    np.testing.assert_allclose(M, 0, atol=1e-9 * Ftot)
    # the node-level force is the virtual work of Q_w: Q_q · ∂q/∂φ1 = Q_w[5]
    Q = el.force(0.0, q, np.zeros(14))
    h = 1e-7
    dq = (np.r_[q_from(np.zeros(3), 0, 0, e1 + h), q[7:]] - np.r_[q_from(np.zeros(3), 0, 0, e1 - h), q[7:]]) / (2 * h)
    assert Q @ dq == pytest.approx(Qw[5], rel=1e-5)


def test_backlash_both_flanks():
    k0 = 1e9
    bn = 2e-4
    el = element(gap=None, mu=0.0, damping_ratio_coef=0.0, half_backlash=bn,
                 stiffness=lambda p: (np.full(S, k0), np.zeros(S)))
    lever = RB1 * np.cos(BETA_B)

    def F_of(delta):
        q = np.r_[q_from(np.zeros(3), 0, 0, delta / lever), q_from(np.zeros(3), 0, 0, 0.0)]
        w, w_t, _, phis, om, _ = el.small_motion(q, np.zeros(14), 0.0)
        return el.slices(w, w_t, phis, om)["F"]

    np.testing.assert_allclose(F_of(1e-5), k0 * 1e-5, rtol=1e-6)           # drive flank
    np.testing.assert_allclose(F_of(-1e-5), 0.0)                             # inside the clearance
    np.testing.assert_allclose(F_of(-2 * bn + 1e-6), 0.0)                    # just before the back flank
    np.testing.assert_allclose(F_of(-2 * bn - 1e-5), -k0 * 1e-5, rtol=1e-4)  # back flank pressed


def test_damping_off_in_contact_loss():
    k0, cr = 1e9, 1e-5
    el = element(gap=None, mu=0.0, damping_ratio_coef=cr, stiffness=lambda p: (np.full(S, k0), np.zeros(S)))
    lever = RB1 * np.cos(BETA_B)
    for delta, in_contact in [(1e-5, True), (-5e-5, False)]:
        q = np.r_[q_from(np.zeros(3), 0, 0, delta / lever), q_from(np.zeros(3), 0, 0, 0.0)]
        qt = np.zeros(14)
        # closing velocity: pinion spin rate 0.1 rad/s → δ̇ = lever·0.1 (EP rate of a z spin)
        qfd = np.r_[q_from(np.zeros(3), 0, 0, delta / lever + 1e-6), q[7:]]
        qt[:7] = (qfd[:7] - q[:7]) / 1e-6 * 0.1
        F = el.force(0.0, q, qt)
        Jd = el.jacobian(0.0, q, qt, 0.0, 1.0)
        w, w_t, _, phis, om, _ = el.small_motion(q, qt, 0.0)
        Fs = el.slices(w, w_t, phis, om)["F"]
        if in_contact:
            np.testing.assert_allclose(Fs, k0 * delta + cr * k0 * lever * 0.1, rtol=1e-4)
            assert np.abs(Jd).max() > 0
        else:
            assert np.all(Fs == 0) and np.all(F == 0) and np.all(Jd == 0)


def test_friction_moment_arm_and_smooth_sign_through_pitch_point():
    """One slice, friction only: pinion torque = −F (r_b1 cos β_b + μ σ(s)(s + r_w1 sin α_wt)), with
    σ = tanh(s/s_eps) continuous through the pitch point s = 0."""
    k0, mu, seps = 1e9, 0.15, 1e-3
    g1 = half_mesh_geometry([0, 0, 0], [A, 0, 0], +1, ALPHA_T, BETA_B, +1, R1, [0.0], ra1=R1 + MN, ra2=R2 + MN,
                            rb1=RB1, rb2=RB2, p_bt=P_BT, teeth1=Z1)
    el = SlicedHalfMesh(g1, lambda p: (np.array([k0]), np.zeros(1)), None, P_REF, P_REF,
                        lambda t: (0.0, 0.0, OMEGA1, -OMEGA1 * Z1 / Z2), mu=mu, s_eps=seps)
    lever = RB1 * np.cos(BETA_B)
    e1 = 1e-5 / lever
    torques, svals = [], []
    cycles = np.linspace(0, 1, 2001)
    for c in cycles:
        phi1 = c * 2 * np.pi / Z1
        el.nominal = lambda t, p=phi1: (p, -p * Z1 / Z2, OMEGA1, -OMEGA1 * Z1 / Z2)
        q = np.r_[q_from(np.zeros(3), 0, 0, phi1 + e1), q_from(np.zeros(3), 0, 0, -phi1 * Z1 / Z2)]
        w, w_t, _, phis, om, _ = el.small_motion(q, np.zeros(14), 0.0)
        st = el.slices(w, w_t, phis, om)
        Qw = el._qw(st, phis)
        torques.append(Qw[5])
        F = st["F"][0]
        c_act = ((phi1 + e1) * Z1 / (2 * np.pi)) % 1.0   # the contact points follow the actual pinion angle
        s = g1.s_start + (c_act + np.arange(6)) * P_BT
        s = s[s <= g1.s_end]
        sig = np.tanh(s / seps)
        expect = -F * lever - mu * F * np.mean(sig * (s + R1 * np.sin(ALPHA_T)))
        svals.append(expect)
    torques, svals = np.array(torques), np.array(svals)
    np.testing.assert_allclose(torques, svals, rtol=1e-9)
    # friction changes sign through the pitch point: friction torque at the pitch passage is continuous
    fr = torques + k0 * 1e-5 * lever
    # find the cycle where a tooth crosses s = 0; the jump between neighbour samples (Δs = P_BT/2000)
    # must be bounded by the tanh slope, not by the full 2μF·arm sign jump
    ds = P_BT / 2000
    c0 = (0 - g1.s_start) / P_BT % 1.0
    i0 = int(round(c0 * 2000))
    local = np.abs(np.diff(fr[max(i0 - 3, 0):i0 + 3]))
    assert local.max() < 1.5 * mu * k0 * 1e-5 * (R1 * np.sin(ALPHA_T)) * ds / seps
    # far from the pitch point the sign is saturated: |σ| = 1 within 1e-6 beyond 8 s_eps
    assert np.tanh(8.0) > 1 - 1e-6


@pytest.mark.parametrize("e1", [3e-5, -2e-3])
def test_fast_path_equals_reference_path(e1):
    """The Exudyn-facing force/Jacobian (tabulated friction) agree with the slice-by-slice reference path
    used for the result channels (friction table: 2048 points per cycle, tanh smoothing 2 mm)."""
    rng = np.random.default_rng(3)
    el = element()
    t = 0.0071
    q, qt = state(rng, t, e1, 0.0)
    F_fast, F_ref = el.force(t, q, qt), el.force_reference(t, q, qt)
    np.testing.assert_allclose(F_fast, F_ref, rtol=1e-5, atol=1e-6 * np.abs(F_ref).max())
    J_fast, J_ref = el.jacobian(t, q, qt, 0.7, 0.3), el.jacobian_reference(t, q, qt, 0.7, 0.3)
    np.testing.assert_allclose(J_fast, J_ref, rtol=1e-4, atol=1e-4 * np.abs(J_ref).max())


@pytest.mark.slow        # the first run compiles the numba kernel (≈ 15 s CPU)
@pytest.mark.parametrize("e1", [3e-5, -2e-3])
def test_compiled_kernel_equals_numpy_path(e1):
    from gearbox_mbs.contact.mesh_force import TabulatedStiffness

    tab = TabulatedStiffness.from_function(lambda ph: np.array([k_var(p * 2 * np.pi / Z1)[0] for p in ph]), S,
                                           Z1 / (2 * np.pi))
    rng = np.random.default_rng(5)
    t = 0.0031
    q, qt = state(rng, t, e1, 0.0)
    a = element(stiffness=tab)
    b = element(stiffness=tab, compiled=True)
    np.testing.assert_allclose(b.force(t, q, qt), a.force(t, q, qt), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(b.jacobian(t, q, qt, 0.6, 0.4), a.jacobian(t, q, qt, 0.6, 0.4), rtol=1e-9, atol=1e-3)


def test_node_laws_jacobians_match_finite_differences():
    """Speed drive, bearing tilt spring and load torque (single-node laws on Euler-parameter nodes)."""
    from gearbox_mbs.mbs.laws import AxialTorque, SpeedDrive, TiltSpring

    rng = np.random.default_rng(7)
    t = 0.02
    q = q_from(rng.normal(0, 1e-5, 3), 3e-4, -2e-4, OMEGA1 * t + 0.01)
    qt = rng.normal(0, 1e-2, 7)
    laws = [SpeedDrive(P_REF, lambda tt: (OMEGA1 * tt, OMEGA1), 1e7, 1e5), TiltSpring(P_REF, 2e8, 3e4),
            AxialTorque(P_REF, lambda tt: 5e5 * tt, -1.0)]
    h = 1e-8
    for law in laws:
        for fq, fqt in ((1.0, 0.0), (0.0, 1.0)):
            J = law.jacobian(t, q, qt, fq, fqt)
            Jfd = np.empty((7, 7))
            for i in range(7):
                d = np.zeros(7)
                d[i] = h
                if fq:
                    Jfd[:, i] = -(law.force(t, q + d, qt) - law.force(t, q - d, qt)) / (2 * h)
                else:
                    Jfd[:, i] = -(law.force(t, q, qt + d) - law.force(t, q, qt - d)) / (2 * h)
            scale = max(np.abs(Jfd).max(), 1.0)
            assert np.abs(J - Jfd).max() < 1e-5 * scale, type(law).__name__


def _positions(phi1):
    """A smooth made-up contact-position table s̄_j(φ1) [m] (±20 mm over a mesh cycle, slice-dependent)."""
    ph = np.arange(256) / 256
    return TabulatedStiffness(0.02 * np.sin(2 * np.pi * (ph[:, None] + ZETA[None, :] / 0.3)), phi1)


@pytest.mark.parametrize("e1", [3e-5, -2e-3])   # drive-flank contact / back-flank contact
def test_contact_position_jacobian_and_paths(e1):
    """Load-weighted contact positions: the analytic Jacobian against finite differences (fast and reference
    paths), and the fast path against the reference path."""
    tab = TabulatedStiffness.from_function(lambda ph: np.array([k_var(p * 2 * np.pi / Z1)[0] for p in ph]), S,
                                           Z1 / (2 * np.pi), n_table=256)
    el = element(stiffness=tab, contact_position=_positions(Z1 / (2 * np.pi)))
    rng = np.random.default_rng(2)
    t = 0.0123
    q, qt = state(rng, t, e1, 0.0)
    J, Jt = el.jacobian(t, q, qt, 1.0, 0.0), el.jacobian(t, q, qt, 0.0, 1.0)
    Jfd, Jtfd = fd_jacobians(el, t, q, qt)
    assert np.max(np.abs(J - Jfd)) < 1e-5 * np.max(np.abs(J))
    assert np.max(np.abs(Jt - Jtfd)) < 1e-5 * np.max(np.abs(Jt))
    np.testing.assert_allclose(el.force(t, q, qt), el.force_reference(t, q, qt), rtol=1e-5,
                               atol=1e-6 * np.abs(el.force(t, q, qt)).max())
    Jr = el.jacobian_reference(t, q, qt, 0.7, 0.3)
    np.testing.assert_allclose(el.jacobian(t, q, qt, 0.7, 0.3), Jr, rtol=1e-4, atol=1e-4 * np.abs(Jr).max())


def test_contact_position_moves_the_normal_force_along_the_line_of_action():
    """With every slice at s̄ = 15 mm, the generalised force of half 2 is the normal force at P + s̄ t + ζ e_z
    (moment by explicit cross products); the spin moments (±r_b cos β_b ΣF) are unchanged."""
    sbar = 0.015
    const = TabulatedStiffness(np.full((4, S), sbar), Z1 / (2 * np.pi))
    kw = dict(gap=None, mu=0.0, damping_ratio_coef=0.0, stiffness=TabulatedStiffness(np.full((4, S), 1e9), Z1 / (2 * np.pi)))
    pitch, moved = element(**kw), element(contact_position=const, **kw)
    w, wt = np.zeros(12), np.zeros(12)
    w[5] = 2e-5
    Qp, Qm = pitch.force_small(0.0, w, wt), moved.force_small(0.0, w, wt)
    np.testing.assert_allclose(Qm[[0, 1, 2, 5, 6, 7, 8, 11]], Qp[[0, 1, 2, 5, 6, 7, 8, 11]], rtol=1e-12)
    ez, ec = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    t_dir = np.sin(ALPHA_T) * ec + np.cos(ALPHA_T) * np.cross(ez, ec)
    n = np.cos(BETA_B) * t_dir + np.sin(BETA_B) * ez
    c2 = np.array([A, 0.0, 0.245])
    P = np.array([0.0, 0.0, 0.245]) + R1 * ec
    F = 1e9 * RB1 * np.cos(BETA_B) * 2e-5
    m2 = sum(np.cross(P + sbar * t_dir + z * ez - c2, F * n) for z in ZETA)
    np.testing.assert_allclose(Qm[9:12], m2, rtol=1e-9, atol=1e-9 * F)
    assert np.abs(Qm[9:11] - Qp[9:11]).max() > 1e-3 * F         # the tilting moment did move


@pytest.mark.slow        # compiles the numba kernels on first use
def test_compiled_kernel_with_contact_positions_equals_numpy_path():
    tab = TabulatedStiffness.from_function(lambda ph: np.array([k_var(p * 2 * np.pi / Z1)[0] for p in ph]), S,
                                           Z1 / (2 * np.pi), n_table=256)
    pos = _positions(Z1 / (2 * np.pi))
    rng = np.random.default_rng(8)
    t = 0.0047
    q, qt = state(rng, t, 3e-5, 0.0)
    a, b = element(stiffness=tab, contact_position=pos), element(stiffness=tab, contact_position=pos, compiled=True)
    np.testing.assert_allclose(b.force(t, q, qt), a.force(t, q, qt), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(b.jacobian(t, q, qt, 0.6, 0.4), a.jacobian(t, q, qt, 0.6, 0.4), rtol=1e-9, atol=1e-3)
    W = rng.normal(scale=2e-6, size=(5, 12))
    W[:, 5] += 3e-5
    Wt = rng.normal(scale=1e-4, size=(5, 12))
    ca, cb = a.channels_small(np.linspace(0, 0.01, 5), W, Wt), b.channels_small(np.linspace(0, 0.01, 5), W, Wt)
    np.testing.assert_allclose(cb["slice_force"], ca["slice_force"], rtol=1e-9, atol=1e-6)
