"""gearbox_mbs.mbs.shaft: the beams' damping force on the nonlinear formulation's nodes."""

import math

import numpy as np
import pytest
import scipy.linalg as sla

from gearbox_mbs.fem.shaft_fe import shaft_matrices
from gearbox_mbs.mbs.shaft import P_REF_Z, ShaftDamping, _ep_g

L, D_SHAFT, E, NU, RHO = 1.0, 0.05, 2.0e11, 0.3, 7850.0


def _sections(n_el):
    A, I = math.pi * D_SHAFT ** 2 / 4, math.pi * D_SHAFT ** 4 / 64
    G = E / (2 * (1 + NU))
    K = np.diag([E * A, 0.9 * G * A, 0.9 * G * A, G * 2 * I, E * I, E * I])
    return [dict(stiffness=K, mass_per_length=RHO * A, inertia=RHO * np.diag([2 * I, I, I]))] * n_el


def test_damping_force_vanishes_for_rigid_motions_and_is_beta_k_on_deformation():
    # a rigid motion of the whole shaft (translation, whirl about x, a fast spin about its axis, at any
    # attitude the spin has reached) gives no damping force; a deformation rate gives −β K [v; ω] (identity)
    n_el = 6
    z = np.linspace(0.0, L, n_el + 1)
    law = ShaftDamping(z, _sections(n_el), 1e-4)
    rng = np.random.default_rng(1)
    spin = 2.3                                        # rad turned about z already
    p = np.array([math.cos(spin / 2), 0, 0, math.sin(spin / 2)])
    # Euler parameters of the reference rotation followed by the spin: p_spin ⊗ P_REF_Z
    p0, v0 = p[0], p[1:]
    r0, w0 = P_REF_Z[0], P_REF_Z[1:]
    pn = np.concatenate([[p0 * r0 - v0 @ w0], p0 * w0 + r0 * v0 + np.cross(v0, w0)])
    q = np.tile(np.concatenate([[0.0, 0.0, 0.0], pn - P_REF_Z]), n_el + 1)
    G = _ep_g(np.tile(pn, (n_el + 1, 1)))
    omega = np.array([0.7, -0.2, 300.0])             # rigid: spin 300 rad/s plus a whirl
    v_lin = np.array([1e-3, -2e-3, 5e-4])
    q_t = np.zeros(7 * (n_el + 1))
    for i, zi in enumerate(z):
        r = np.array([0.0, 0.0, zi])
        q_t[7 * i:7 * i + 3] = v_lin + np.cross(omega, r)
        q_t[7 * i + 3:7 * i + 7] = np.linalg.pinv(G[i]) @ omega          # ṗ with G ṗ = ω (ṗ ⊥ p)
    assert np.abs(law.force(0.0, q, q_t)).max() < 1e-9 * 1e-4 * E * D_SHAFT ** 2
    # a deformation rate: node velocities only (no rotation rates): F = −β K v on the translations
    qt2 = np.zeros_like(q_t)
    vel = rng.normal(size=(n_el + 1, 3))
    qt2.reshape(-1, 7)[:, :3] = vel
    K = shaft_matrices(z, _sections(n_el))[0].toarray()
    full = np.zeros((n_el + 1, 6))
    full[:, :3] = vel
    want = -(1e-4 * K @ full.ravel()).reshape(-1, 6)
    got = law.force(0.0, q, qt2).reshape(-1, 7)
    assert np.allclose(got[:, :3], want[:, :3], rtol=1e-12, atol=1e-9 * np.abs(want).max())
    assert np.allclose(got[:, 3:], np.einsum("nij,ni->nj", G, want[:, 3:]), rtol=1e-12,
                       atol=1e-9 * np.abs(want).max())
    # the Jacobian is the derivative of the force with respect to the rates (it is linear in them)
    J = law.jacobian(0.0, q, q_t, 1.0, 1.0).toarray()
    assert np.allclose(-J @ qt2, law.force(0.0, q, qt2), rtol=1e-10, atol=1e-9 * np.abs(want).max())


@pytest.mark.slow        # an Exudyn run of 3000 steps
def test_ringing_cantilever_decays_at_half_beta_omega():
    # a Ø 50 mm × 1 m steel cantilever along z of 8 geometrically exact beams on Euler-parameter nodes (as the
    # nonlinear formulation's shafts), clamped at z = 0, knocked at the tip, rings: stiffness-proportional
    # damping gives its first bending mode ζ₁ = β ω₁ / 2 (closed form for D = β K; ω₁ from the FE K, M of the
    # same elements). Measured by a damped cosine fitted to the tip (Newmark: no numerical damping); without
    # ShaftDamping the beams do not decay at all (validation/exudyn_beam_damping.py)
    import exudyn as exu
    from exudyn.itemInterface import (Force, GenericJoint, MarkerBodyRigid, MarkerNodePosition, MarkerNodeRigid,
                                      NodeRigidBodyEP, ObjectBeamGeometricallyExact, ObjectGround, SensorNode)
    import exudyn.itemInterface as eii

    from gearbox_mbs.mbs.builder import _add_generic

    n_el, beta = 8, 2e-4
    z = np.linspace(0.0, L, n_el + 1)
    secs = _sections(n_el)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    nodes = [mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[0, 0, float(zi)] + list(P_REF_Z))) for zi in z]
    for e in range(n_el):
        sec = exu.BeamSection()
        sec.stiffnessMatrix = secs[e]["stiffness"]
        sec.massPerLength = secs[e]["mass_per_length"]
        sec.inertia = secs[e]["inertia"]
        mbs.AddObject(ObjectBeamGeometricallyExact(nodeNumbers=[nodes[e], nodes[e + 1]], length=L / n_el,
                                                   sectionData=sec))
    _add_generic(mbs, eii, nodes, ShaftDamping(z, secs, beta))
    ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=mbs.AddObject(ObjectGround())))
    mbs.AddObject(GenericJoint(markerNumbers=[ground, mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))],
                               constrainedAxes=[1] * 6))
    tip = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1]))
    mbs.AddLoad(Force(markerNumber=tip, loadVector=[0, 0, 0],
                      loadVectorUserFunction=lambda mbs_, t, load: [0, 1000.0 if t < 0.002 else 0.0, 0]))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=nodes[-1], outputVariableType=exu.OutputVariableType.Position,
                                      storeInternal=True))
    mbs.Assemble()
    st = exu.SimulationSettings()
    st.timeIntegration.endTime = 0.3
    st.timeIntegration.numberOfSteps = 3000
    st.timeIntegration.newton.relativeTolerance = 1e-8
    st.timeIntegration.generalizedAlpha.useNewmark = True
    st.timeIntegration.generalizedAlpha.useIndex2Constraints = True
    st.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    st.solution.file.write = False
    st.timeIntegration.verboseMode = 0
    exu.SolveDynamic(mbs, st)
    data = mbs.GetSensorStoredData(sensor)
    t, y = data[:, 0], data[:, 2]
    # ω₁ of the clamped FE model (rows/cols of node 0 removed), the start of the fit
    K, M, _ = shaft_matrices(z, secs)
    keep = np.arange(6, K.shape[0])
    w2 = sla.eigh(K.toarray()[np.ix_(keep, keep)], M.toarray()[np.ix_(keep, keep)], eigvals_only=True)
    om1 = math.sqrt(w2[w2 > 1.0][0])
    # a damped cosine fitted to the tip from 0.1 s (the higher modes, ζ ≥ 6 ζ₁, have decayed by e⁻¹⁰ there)
    from scipy.optimize import curve_fit

    sel = t > 0.1

    def ring(tt, a, sigma, omega, phase, c):
        return a * np.exp(-sigma * (tt - 0.1)) * np.cos(omega * tt + phase) + c
    (a, sigma, omega, _, _), _ = curve_fit(ring, t[sel], y[sel], p0=[np.abs(y[sel]).max(), 1.0, om1, 0.0, 0.0])
    assert omega == pytest.approx(om1, rel=0.01)
    assert sigma / omega == pytest.approx(beta * omega / 2, rel=0.02)         # measured 0.1 % here
