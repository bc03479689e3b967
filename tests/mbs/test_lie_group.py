"""Lie-group node coordinates as Euler-parameter coordinates (gearbox_mbs.mbs.lie_group): the maps against
scipy's rotations (an independent implementation), the tangent map against finite differences of the rotation
group, the force laws' virtual work, and the whole gearbox on both node types."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gearbox_mbs.mbs.laws import AxialTorque
from gearbox_mbs.mbs.lie_group import euler_parameter_coordinates, LieGroupNodes, NU_REF_Z
from gearbox_mbs.mbs.shaft import _ep_g, P_REF_Z

RNG = np.random.default_rng(4)


def quat(rot):
    """Scalar-first unit quaternion of a scipy Rotation, p₀ ≥ 0."""
    x, y, z, w = rot.as_quat()
    p = np.array([w, x, y, z])
    return p if p[0] >= 0 else -p


def lie_state(n):
    """n random Lie-group node states (q, q_t) (n, 6) around the shaft reference rotation."""
    q = np.concatenate([RNG.normal(0, 1e-3, (n, 3)), RNG.normal(0, 1.0, (n, 3))], axis=1)
    qt = np.concatenate([RNG.normal(0, 0.1, (n, 3)), RNG.normal(0, 50.0, (n, 3))], axis=1)
    return q, qt


def test_euler_parameters_are_scipys_quaternion_of_the_rotation_vector():
    q, qt = lie_state(20)
    q7, _, _ = euler_parameter_coordinates(q, qt)
    for k in range(20):
        p = q7[k, 3:] + P_REF_Z
        ref = quat(Rotation.from_rotvec(NU_REF_Z + q[k, 3:]))
        assert np.allclose(p if p[0] >= 0 else -p, ref, atol=1e-13)
        np.testing.assert_allclose(q7[k, :3], q[k, :3])
    # the reference rotation maps the beam axis (local x) onto global z, so a spin about global z is one about
    # local x in the body frame (the builder's initial angular velocity)
    R_ref = Rotation.from_rotvec(NU_REF_Z).as_matrix()
    np.testing.assert_allclose(R_ref @ [1, 0, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(R_ref.T @ [0, 0, 7.0], [7.0, 0, 0], atol=1e-14)


def test_tangent_map_is_the_derivative_along_a_body_frame_increment_and_maps_omega():
    # R → R exp(ε δΔ̃): (p(ε) − p) / ε → B δΔ (first order in ε); and G(p) B ω̄ = R ω̄ (body → global angular
    # velocity), G the Euler-parameter map the force laws use
    q, qt = lie_state(10)
    q7, qt7, B = euler_parameter_coordinates(q, qt)
    eps = 1e-7
    for k in range(10):
        nu = NU_REF_Z + q[k, 3:]
        p = quat(Rotation.from_rotvec(nu))
        d = RNG.normal(size=3)
        p_eps = quat(Rotation.from_rotvec(nu) * Rotation.from_rotvec(eps * d))
        Bk = B[k] if np.dot(q7[k, 3:] + P_REF_Z, p) > 0 else -B[k]
        np.testing.assert_allclose((p_eps - p) / eps, Bk @ d, atol=1e-6)
        G = _ep_g((q7[k, 3:] + P_REF_Z)[None, :])[0]
        R = Rotation.from_rotvec(nu).as_matrix()
        np.testing.assert_allclose(G @ qt7[k, 3:], R @ qt[k, 3:], rtol=1e-12, atol=1e-9)


def test_a_torque_law_on_lie_group_nodes_gives_the_body_frame_torque():
    # the load torque T about global z, written on Euler parameters (Q_p = Gᵀ M), on a Lie-group node spun by α
    # about z: the generalised force on the body-frame increment is Rᵀ (0, 0, T) — the body-frame torque
    # (virtual work δW = T e_zᵀ R δΔ)
    T = 1234.5
    law = LieGroupNodes(AxialTorque(P_REF_Z, lambda t: T), 1)
    for alpha in (0.0, 0.7, 2.9, -2.0, 3.1):
        nu = (Rotation.from_rotvec([0, 0, alpha]) * Rotation.from_rotvec(NU_REF_Z)).as_rotvec()
        q = np.r_[1e-4, -2e-4, 3e-4, nu - NU_REF_Z]
        Q = law.force(0.0, q, np.zeros(6))
        R = Rotation.from_rotvec(nu).as_matrix()
        np.testing.assert_allclose(Q[:3], 0.0, atol=1e-12)
        np.testing.assert_allclose(Q[3:], R.T @ [0, 0, T], rtol=1e-10, atol=1e-9)


def test_time_series_keep_one_sign_of_the_euler_parameters():
    # a node spinning through several revolutions: the rotation vector wraps at |ν| = π, the Euler parameters
    # of the series stay continuous (each sample on the side of the previous one), the rotation unchanged
    ang = np.linspace(0, 6 * np.pi, 400)
    nu = np.array([(Rotation.from_rotvec([0, 0, a]) * Rotation.from_rotvec(NU_REF_Z)).as_rotvec() for a in ang])
    q = np.concatenate([np.zeros((400, 3)), nu - NU_REF_Z], axis=1)
    q7, _, _ = euler_parameter_coordinates(q, np.zeros_like(q), continuous=True)
    p = q7[:, 3:] + P_REF_Z
    assert np.all(np.einsum("ij,ij->i", p[1:], p[:-1]) > 0.99)
    for k in (0, 133, 399):
        np.testing.assert_allclose(Rotation.from_quat(np.r_[p[k, 1:], p[k, 0]]).as_matrix(),
                                   Rotation.from_rotvec(nu[k]).as_matrix(), atol=1e-12)


def test_shaft_damping_on_lie_group_nodes_its_velocity_jacobian_is_exact():
    # ShaftDamping (−β K [v; ω]) is linear in the velocities: through the Lie-group map its Jacobian by q_t,
    # Tᵀ J T, equals the finite difference of the mapped force by q_t (to rounding)
    from gearbox_mbs.mbs.shaft import ShaftDamping

    E, G, A, I = 2e11, 7.7e10, 2e-3, 3e-7
    section = dict(stiffness=np.diag([E * A, 0.9 * G * A, 0.9 * G * A, 2 * G * I, E * I, E * I]),
                   mass_per_length=7850 * A, inertia=7850 * np.diag([2 * I, I, I]))
    law = LieGroupNodes(ShaftDamping(np.linspace(0, 0.3, 4), [section] * 3, 1e-4), 4)
    q, qt = lie_state(4)
    q, qt = q.ravel(), qt.ravel()
    J = law.jacobian(0.0, q, qt, 0.0, 1.0).toarray()
    F0 = law.force(0.0, q, qt)
    num = np.empty_like(J)
    for k in range(qt.size):
        d = np.zeros_like(qt)
        d[k] = 1e-3
        num[:, k] = -(law.force(0.0, q, qt + d) - F0) / 1e-3
    np.testing.assert_allclose(J, num, atol=1e-8 * np.abs(num).max())


def _both_node_types(steps_per_mesh):
    from gearbox_mbs.catalog.scenarios import baseline
    from gearbox_mbs.simulation import Simulation

    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    runs = {}
    for nodes in ("lie-group", "euler-parameters"):
        s = sc.with_(solver=sc.solver.with_(rotation_nodes=nodes, newton_rtol=1e-8, steps_per_mesh=steps_per_mesh))
        runs[nodes] = Simulation(gb, s, quiet=True, t_end=0.03, formulation="nonlinear").run()
    lg, ep = runs["lie-group"], runs["euler-parameters"]
    assert lg.status == ep.status == "ok"
    diff = {kind: max(np.abs(lg[k] - ep[k]).max() / np.abs(ep[k]).max() for k in ep.channels
                      if k.startswith(kind) and np.abs(ep[k]).max() > 0)
            for kind in ("mesh_force.", "dte.", "bearing_force.")}
    return lg, ep, diff


def test_gearbox_on_lie_group_and_euler_parameter_nodes_agree():
    # the seed-002 test gearbox, 0.03 s, Newton tolerance 1e-8: the same physics on either node type — mesh
    # forces and DTE within 5e-5, bearing forces within 1e-4 of their largest value (measured 1.7e-5 and 6e-5:
    # the two integrate the rotations differently; the difference falls with the step, next test) — and
    # fewer Newton iterations per step on the Lie group (measured 2.0 against 4.1)
    lg, ep, diff = _both_node_types(40)
    assert diff["mesh_force."] < 5e-5 and diff["dte."] < 5e-5 and diff["bearing_force."] < 1e-4
    assert lg.stats["newton_iterations"] < 0.7 * ep.stats["newton_iterations"]


@pytest.mark.slow
def test_lie_group_and_euler_parameter_nodes_converge_together_with_the_step():
    # halving the step (40 → 80 per mesh period) brings the two node types ≥ 3× closer (measured 3.6× on the
    # mesh force, 4.8× on the bearing forces): their difference is time discretisation, not a model difference
    d40, d80 = _both_node_types(40)[2], _both_node_types(80)[2]
    for kind in ("mesh_force.", "bearing_force."):
        assert d80[kind] < d40[kind] / 3, kind
