"""Sliced half-mesh: no slice pulls (damped force clamped at 0), its Jacobian across the clamp, Coulomb friction
per slice, friction moments (axial and tilting) and the friction / total-contact-force channels.

References: the unilateral contact law (a contact force never pulls), central finite differences, Coulomb's law
|F_t| = μ |F_n| in sliding, and moments recomputed here from explicit contact points with cross products (all
independent of the law's row vectors)."""

import numpy as np
import pytest

from gearbox_mbs.contact.mesh_force import half_mesh_geometry, SlicedHalfMesh, TabulatedStiffness
from helpers import A, ALPHA_T, BETA_B, MN, P_BT, P_REF, R1, R2, RB1, RB2, Z1, Z2

S = 5
ZETA = np.linspace(-0.1, 0.1, S)
K0 = 1e9                  # slice stiffness [N/m]
CR = 1e-5                 # damping / stiffness [s]
LEVER = RB1 * np.cos(BETA_B)
C1, C2 = np.array([0.0, 0.0, 0.245]), np.array([A, 0.0, 0.245])


def law(mu=0.0, compiled=False, seps=1e-3, zeta=ZETA, phase=None, bn=2e-4):
    s = len(zeta)
    geom = half_mesh_geometry(C1, C2, +1, ALPHA_T, BETA_B, +1, R1, zeta, ra1=R1 + MN, ra2=R2 + MN, rb1=RB1,
                              rb2=RB2, p_bt=P_BT, phase=np.zeros(s) if phase is None else phase, teeth1=Z1)
    st = TabulatedStiffness(np.full((4, s), K0), Z1 / (2 * np.pi))
    return SlicedHalfMesh(geom, st, None, P_REF, P_REF, lambda t: (0.0, 0.0, 60.0, -60.0 * Z1 / Z2),
                          damping_ratio_coef=CR, half_backlash=bn, mu=mu, s_eps=seps, compiled=compiled)


def spin_state(delta, delta_t):
    """Small-motion coordinates (12,) with every slice compressed by ``delta`` [m] at the rate ``delta_t``
    [m/s] (a pinion spin deviation: δ = r_b1 cos β_b ε)."""
    w, wt = np.zeros(12), np.zeros(12)
    w[5], wt[5] = delta / LEVER, delta_t / LEVER
    return w, wt


@pytest.mark.parametrize("flank", ["drive", "back"])
def test_damped_slice_never_pulls(flank):
    el = law()
    bn = el.half_backlash
    if flank == "drive":
        w, wt = spin_state(1e-7, -0.1)           # k δ = 100 N, c δ̇ = −1000 N: would pull with −900 N
        raw = K0 * (1e-7 + CR * -0.1)
        assert raw < 0
    else:
        w, wt = spin_state(-2 * bn - 1e-7, +0.1)  # back flank pressed by 0.1 µm, separating fast
        raw = K0 * (-1e-7 + CR * 0.1)
        assert raw > 0
    Q = el.force_small(0.0, w, wt)
    np.testing.assert_array_equal(Q, 0.0)
    ch = el.channels_small(np.zeros(1), w[None], wt[None])
    np.testing.assert_array_equal(ch["slice_force"], 0.0)
    assert ch["contact_fraction"][0] == 0.0 and ch["contact_force"][0] == 0.0
    # while it presses, the force is k δ + c δ̇ (the clamp changes nothing there)
    w, wt = spin_state(1e-6, -0.05)
    ch = el.channels_small(np.zeros(1), w[None], wt[None])
    np.testing.assert_allclose(ch["slice_force"][0], K0 * (1e-6 - CR * 0.05), rtol=1e-9)


@pytest.mark.slow        # compiles the numba kernels on first use
@pytest.mark.parametrize("delta, delta_t", [(1e-7, -0.1), (1e-6, -0.05), (-4e-4 - 1e-7, 0.1)])
def test_compiled_kernel_clamps_as_the_numpy_law(delta, delta_t):
    a, b = law(mu=0.15), law(mu=0.15, compiled=True)
    w, wt = spin_state(delta, delta_t)
    np.testing.assert_allclose(b.force_small(0.0, w, wt), a.force_small(0.0, w, wt), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(b.jacobian_small(0.0, w, wt, 0.6, 0.4), a.jacobian_small(0.0, w, wt, 0.6, 0.4),
                               rtol=1e-10, atol=1e-6)
    ca = a.channels_small(np.zeros(1), w[None], wt[None])
    cb = b.channels_small(np.zeros(1), w[None], wt[None])
    for key in ("force", "friction", "contact_force", "contact_fraction"):
        np.testing.assert_allclose(cb[key], ca[key], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("mu", [0.0, 0.15])
@pytest.mark.parametrize("side", [+1, -1])   # just pressing / just clamped
def test_jacobian_matches_finite_differences_across_the_clamp(mu, side):
    el = law(mu=mu)
    el.jacobian_assumes_contact = False
    delta = 1e-6
    # δ + c_r δ̇ = side × 1e-8 m: 10 N per slice on either side of the kink, far beyond the FD steps below
    delta_t = (side * 1e-8 - delta) / CR
    w, wt = spin_state(delta, delta_t)
    rng = np.random.default_rng(11)
    w[[0, 1, 2, 6, 7, 8]] += rng.normal(0, 1e-10, 6)     # small translations; the slices stay on the same side
    h, ht = 1e-12, 1e-9
    Jq = el.jacobian_small(0.0, w, wt, 1.0, 0.0)
    Jt = el.jacobian_small(0.0, w, wt, 0.0, 1.0)
    fd_q, fd_t = np.empty((12, 12)), np.empty((12, 12))
    for i in range(12):
        d = np.zeros(12)
        d[i] = h
        fd_q[:, i] = -(el.force_small(0.0, w + d, wt) - el.force_small(0.0, w - d, wt)) / (2 * h)
        d[i] = ht
        fd_t[:, i] = -(el.force_small(0.0, w, wt + d) - el.force_small(0.0, w, wt - d)) / (2 * ht)
    if side < 0:         # clamped: no force and no stiffness
        assert np.all(Jq == 0) and np.all(Jt == 0) and np.all(el.force_small(0.0, w, wt) == 0)
    else:
        assert np.abs(Jq).max() > 1e8
    scale_q, scale_t = max(np.abs(fd_q).max(), 1.0), max(np.abs(fd_t).max(), 1.0)
    assert np.abs(Jq - fd_q).max() < 1e-5 * scale_q
    assert np.abs(Jt - fd_t).max() < 1e-5 * scale_t


def _teeth_positions(el, phi1, zeta_j=0.0):
    """Distances s_k [m] from the pitch point of the teeth in contact in a slice at ζ = ``zeta_j`` (phase 0)."""
    g = el.geometry
    c = (phi1 * Z1 / (2 * np.pi)) % 1.0
    s = g.s_start + (c + np.arange(6)) * P_BT
    return s[s <= g.s_end]


def test_friction_is_mu_times_normal_force_per_slice_in_sliding():
    mu, seps = 0.15, 1e-4
    el = law(mu=mu, seps=seps)
    # scan a mesh cycle for pinion angles where every tooth in contact is beyond 20 s_eps on one side
    cycles = np.linspace(0.0, 1.0, 400, endpoint=False)
    found = {+1: 0, -1: 0}
    for c in cycles:
        phi1 = c * 2 * np.pi / Z1
        s = _teeth_positions(el, phi1)
        if np.abs(s).min() < 20 * seps or len(np.unique(np.sign(s))) != 1:
            continue
        sign = int(np.sign(s[0]))
        found[sign] += 1
        el.nominal = lambda t, p=phi1: (p, -p * Z1 / Z2, 60.0, -60.0 * Z1 / Z2)
        w, wt = spin_state(1e-5, 0.0)
        ch = el.channels_small(np.zeros(1), w[None], wt[None])
        Fn = ch["slice_force"][0]
        assert np.all(Fn > 0)
        # Coulomb: |F_t| = μ F_n on every slice; its sign reverses with the sliding at the pitch point (s = 0)
        np.testing.assert_allclose(ch["slice_friction"][0], sign * mu * Fn, rtol=1e-6)
        assert ch["friction"][0] == pytest.approx(sign * mu * Fn.sum(), rel=1e-6)
        # total contact force: the normal and the friction force are orthogonal (w_s ⟂ n)
        assert ch["contact_force"][0] == pytest.approx(Fn.sum() * np.sqrt(1 + mu * mu), rel=1e-9)
    assert found[+1] > 10 and found[-1] > 10


def test_friction_moments_from_explicit_contact_points():
    """Generalised force of each half = Σ over slices and teeth of (contact point − centre) × force, with the
    normal force at the pitch point of the slice (P + ζ e_z) and the friction force at each tooth contact
    (P + s_k t + ζ e_z), shared equally between the teeth in contact: the friction's axial (spin) and tilting
    moments."""
    mu, seps = 0.15, 2e-3
    el = law(mu=mu, seps=seps)
    phi1 = 0.37 * 2 * np.pi / Z1
    el.nominal = lambda t: (phi1, -phi1 * Z1 / Z2, 60.0, -60.0 * Z1 / Z2)
    w, wt = spin_state(1e-5, 0.0)
    Qw = el.force_small(0.0, w, wt)               # fast path (tabulated friction weights)
    Qref = el._qw(el.slices(w, wt, np.array([phi1 + w[5], 0.0]), np.array([60.0, 0.0])), np.array([phi1 + w[5]]))
    np.testing.assert_allclose(Qw, Qref, rtol=1e-5, atol=1e-6 * np.abs(Qref).max())
    ez = np.array([0.0, 0.0, 1.0])
    ec = np.array([1.0, 0.0, 0.0])
    et = np.cross(ez, ec)
    t_dir = np.sin(ALPHA_T) * ec + np.cos(ALPHA_T) * et
    n = np.cos(BETA_B) * t_dir + np.sin(BETA_B) * ez
    ws = np.cross(ez, t_dir)
    P = C1 + R1 * ec
    F = K0 * 1e-5
    f2, m2 = np.zeros(3), np.zeros(3)
    s = _teeth_positions(el, phi1 + w[5])
    for z in ZETA:
        pn = P + z * ez
        f2 += F * n
        m2 += np.cross(pn - C2, F * n)
        for sk in s:
            p = P + sk * t_dir + z * ez
            ff = mu * F / len(s) * np.tanh(sk / seps) * ws
            f2 += ff
            m2 += np.cross(p - C2, ff)
    # Q_w of half 2 is the force of gear 1 on gear 2 and its moment about the centre of half 2
    np.testing.assert_allclose(Qw[6:9], f2, rtol=1e-4, atol=1e-6 * F)
    np.testing.assert_allclose(Qw[9:12], m2, rtol=1e-4, atol=1e-6 * F)
    # a single off-centre slice (over the symmetric slices above the friction tilting moments cancel): its friction tilting moment ζ e_z × F_t is carried
    one = law(mu=mu, seps=seps, zeta=np.array([0.08]))
    one.nominal = el.nominal
    Q1 = one.force_small(0.0, w, wt)
    f_t = sum(mu * F / len(s) * np.tanh(sk / seps) for sk in s) * ws
    tilt_expect = np.cross(P + 0.08 * ez - C2, F * n)[:2] + np.cross(0.08 * ez, f_t)[:2]
    np.testing.assert_allclose(Q1[9:11], tilt_expect, rtol=1e-4)
    # action = reaction: the moments about the origin of the forces on both halves cancel
    M = Q1[3:6] + Q1[9:12] + np.cross(C1, Q1[0:3]) + np.cross(C2, Q1[6:9])
    np.testing.assert_allclose(M, 0.0, atol=1e-9 * F)


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_newton_matrix_assumes_contact_on_the_flank_that_carries_the_load(compiled):
    # coast: the back flanks carry the load, two of five slices lifted off by a tilt. The Newton matrix
    # (jacobian_assumes_contact) holds the mesh stiffness on the loaded flank for every slice — it equals the
    # exact Jacobian of the state with all five slices on their back flanks (constant stiffness, no gap
    # functions: the Jacobian depends on the contact set only); assuming drive contact there instead gave a
    # matrix too stiff for the back-flank state
    el = law(compiled=compiled)
    el.jacobian_assumes_contact = True          # as the builders set it
    bn = el.half_backlash
    w, wt = spin_state(-2 * bn - 1e-6, 0.0)
    w[3] += 3e-5
    forces = el.channels_small(np.zeros(1), w[None], wt[None])["slice_force"][0]
    assert np.sum(forces == 0.0) == 2 and np.all(forces[2:] < 0)
    newton = el.jacobian_small(0.0, w, wt, 1.0, 0.3)
    w_all, _ = spin_state(-2 * bn - 1e-5, 0.0)
    exact = law(compiled=compiled)
    exact.jacobian_assumes_contact = False
    assert np.all(exact.channels_small(np.zeros(1), w_all[None], wt[None])["slice_force"][0] < 0)
    np.testing.assert_allclose(newton, exact.jacobian_small(0.0, w_all, wt, 1.0, 0.3), rtol=1e-12, atol=1e-3)
    # drive: slices off their drive flank are assumed there (unchanged)
    w, wt = spin_state(1e-6, 0.0)
    w[3] += 3e-5
    w_drive, _ = spin_state(1e-5, 0.0)
    np.testing.assert_allclose(el.jacobian_small(0.0, w, wt, 1.0, 0.3),
                               exact.jacobian_small(0.0, w_drive, wt, 1.0, 0.3), rtol=1e-12, atol=1e-3)
    # no load yet (every slice free): the drive flanks, or the back flanks for a coast scenario — the first
    # Jacobian of a run, which the linear formulation keeps (a coast run took 4.6 iterations per step on it)
    free, _ = spin_state(-bn, 0.0)
    np.testing.assert_allclose(el.jacobian_small(0.0, free, wt, 1.0, 0.3),
                               exact.jacobian_small(0.0, w_drive, wt, 1.0, 0.3), rtol=1e-12, atol=1e-3)
    el.coast = True
    np.testing.assert_allclose(el.jacobian_small(0.0, free, wt, 1.0, 0.3),
                               exact.jacobian_small(0.0, w_all, wt, 1.0, 0.3), rtol=1e-12, atol=1e-3)
