"""Linear FE rotor matrices (gearbox_mbs.fem.shaft_fe) and the Craig–Bampton condensation
(gearbox_mbs.fem.substructuring).

References: Exudyn's own linearisation of its geometrically exact beam (independent code: the nonlinear
element differentiated by Exudyn), closed forms (static deflection of a Timoshenko cantilever, gyroscopic
whirl of a rigid disk on tilt springs), and the full FE system for the reduction.
"""

import math

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sps

from gearbox_mbs.fem.shaft_fe import NODE_DOF, PHI, TY, UX, element_matrices, gyroscopic_matrix, shaft_matrices
from gearbox_mbs.fem.substructuring import craig_bampton

SECTION = dict(stiffness=np.diag([1e9, 3e8, 3e8, 2e6, 1e6, 1e6]), mass_per_length=10.0,
               inertia=np.diag([0.02, 0.01, 0.01]))


def _exudyn_linearised_element(length):
    """(K, M) of one ObjectBeamGeometricallyExact linearised by Exudyn, in small-motion coordinates."""
    exu = pytest.importorskip("exudyn")
    import exudyn.itemInterface as eii

    import gearbox_mbs.mbs  # noqa: F401  (Exudyn's fast build, as the package uses it)
    from gearbox_mbs.mbs.shaft import P_REF_Z
    from gearbox_mbs.contact.mesh_force import reference_map, tilt_spin

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    nodes = [mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=[0.1, 0.2, z] + list(P_REF_Z))) for z in (0.0, length)]
    sec = exu.BeamSection()
    sec.stiffnessMatrix = SECTION["stiffness"]
    sec.dampingMatrix = np.zeros((6, 6))
    sec.massPerLength = SECTION["mass_per_length"]
    sec.inertia = SECTION["inertia"]
    mbs.AddObject(eii.ObjectBeamGeometricallyExact(nodeNumbers=nodes, length=length, sectionData=sec))
    mbs.Assemble()
    M, K, _ = (np.asarray(a) for a in exu.solver.ComputeLinearizedSystem(mbs, exu.SimulationSettings()))
    L = reference_map(P_REF_Z)
    grad = tilt_spin(L @ P_REF_Z)[3]
    Gp = np.linalg.pinv(grad @ L)          # small rotations (θx, θy, φ) → Euler-parameter changes
    T = np.zeros((14, 12))
    for i in range(2):
        T[7 * i:7 * i + 3, 6 * i:6 * i + 3] = np.eye(3)
        T[7 * i + 3:7 * i + 7, 6 * i + 3:6 * i + 6] = Gp
    return T.T @ K @ T, T.T @ M @ T


def test_element_is_the_linearisation_of_exudyns_beam():
    # independent reference: Exudyn differentiates its nonlinear element; agreement to round-off
    Kx, Mx = _exudyn_linearised_element(0.5)
    K, M = element_matrices(0.5, SECTION)
    assert np.abs(K - Kx).max() <= 1e-9 * np.abs(K).max()
    assert np.abs(M - Mx).max() <= 1e-9 * np.abs(M).max()


def test_cantilever_tip_deflection_converges_to_timoshenko():
    # closed form: δ = F L³/(3 EI) + F L/(κGA); the one-point-shear linear element converges as O(h²)
    EA, GA, GJ, EI = 1e9, 3e8, 2e6, 1e6
    sec = dict(stiffness=np.diag([EA, GA, GA, GJ, EI, EI]), mass_per_length=1.0, inertia=np.diag([1e-3, 5e-4, 5e-4]))
    L, F = 2.0, 1e3
    exact = F * L**3 / (3 * EI) + F * L / GA
    errors = []
    for ne in (8, 16, 32):
        z = np.linspace(0, L, ne + 1)
        K, _, _ = shaft_matrices(z, [sec] * ne)
        free = np.arange(NODE_DOF, K.shape[0])
        f = np.zeros(K.shape[0])
        f[NODE_DOF * ne + UX] = F
        u = sps.linalg.spsolve(K[free][:, free].tocsc(), f[free])
        errors.append(abs(u[NODE_DOF * (ne - 1) + UX] - exact) / exact)
    assert errors[-1] < 2e-3
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.8)          # second order


def test_gyroscopic_whirl_of_a_rigid_disk():
    # a disk (I_d, I_p) on tilt springs k spinning at Ω: ω = (±I_p Ω + √((I_p Ω)² + 4 I_d k)) / (2 I_d)
    Id, Ip, k, Om = 2.0, 3.0, 5e4, 300.0
    M = sps.diags([1.0, 1.0, 1.0, Id, Id, Ip]).tocsr()
    G = gyroscopic_matrix(M, np.array([Om])).toarray()
    K = np.diag([1.0, 1.0, 1.0, k, k, 1.0])
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M.toarray(), K), -np.linalg.solve(M.toarray(), G)]])
    w = np.sort(np.abs(np.linalg.eigvals(A).imag))
    b = Ip * Om
    forward = (b + math.sqrt(b * b + 4 * Id * k)) / (2 * Id)
    backward = (-b + math.sqrt(b * b + 4 * Id * k)) / (2 * Id)
    assert np.min(np.abs(w - forward)) < 1e-9 * forward
    assert np.min(np.abs(w - backward)) < 1e-9 * backward
    assert np.allclose(G, -G.T)


def _supported_shaft(ne=40):
    z = np.linspace(0.0, 1.2, ne + 1)
    sec = dict(stiffness=np.diag([4e9, 1.2e9, 1.2e9, 3e7, 4e7, 4e7]), mass_per_length=120.0,
               inertia=np.diag([0.8, 0.4, 0.4]))
    K, M, _ = shaft_matrices(z, [sec] * ne)
    K = K.tolil()
    for node, kb in ((0, 2e9), (ne, 2e9)):          # bearings on the translations, a torsional spring at one end
        for ax in range(3):
            K[NODE_DOF * node + ax, NODE_DOF * node + ax] += kb
    K[PHI, PHI] += 1e7
    return K.tocsr(), M, ne


@pytest.mark.slow      # ≈ 5 s under load: outside the default suite's budget, run in CI's selection
def test_craig_bampton_static_response_is_exact_and_modes_converge():
    K, M, ne = _supported_shaft()
    mid = ne // 2
    boundary = NODE_DOF * mid + np.arange(NODE_DOF)
    full = np.sort(sla.eigh(K.toarray(), M.toarray(), eigvals_only=True))[:8]
    errs = []
    for cutoff in (2e3, 8e3, 3e4):
        red = craig_bampton(M, K, boundary, cutoff)
        Kr, Mr = red.project(K), red.project(M)
        lam = np.sort(sla.eigh(Kr, Mr, eigvals_only=True))[:8]
        errs.append(np.max(np.abs(lam - full) / full))
        # static load on the boundary: the static modes make the reduced solution exact
        f = np.zeros(K.shape[0])
        f[boundary[UX]] = 1e5
        f[boundary[TY]] = 3e3
        u_full = sps.linalg.spsolve(K.tocsc(), f)
        u_red = red.T @ np.linalg.solve(Kr, red.project_vector(f))
        assert np.abs(u_red - u_full).max() < 1e-9 * np.abs(u_full).max()
        assert np.all(lam >= full * (1 - 1e-9))        # Rayleigh–Ritz: reduced frequencies are upper bounds
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 1e-4         # first 8 eigenvalues within 0.01 % with modes to 30 kHz kept


def test_craig_bampton_rejects_a_bad_cutoff():
    K, M, _ = _supported_shaft(4)
    with pytest.raises(ValueError, match="cutoff_hz"):
        craig_bampton(M, K, [0], 0.0)
