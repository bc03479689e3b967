"""Linear FE rotor matrices of a shaft: two-node shear-deformable (Timoshenko) beam elements (pure numpy).

Coordinates per node (the small-motion vector of :mod:`gearbox_mbs.contact.mesh_force`), beam axis along global z::

    w = [u_x, u_y, u_z, θ_x, θ_y, φ]     [m, m, m, rad, rad, rad]

with θ_x, θ_y the global tilts of the axis (R_x(θ_x) e_z = (0, −sin θ_x, cos θ_x)) and φ the spin
(torsion) angle. The element is the linearisation of Exudyn's ``ObjectBeamGeometricallyExact`` at rest
(linear interpolation, strains at the element midpoint, consistent mass of the linear interpolation), so
that the linear and the nonlinear formulation of the gearbox discretise the shafts identically
(tested against ``exudyn.solver.ComputeLinearizedSystem`` to round-off). Per element of length L:

* strains at the midpoint: ε = Δu_z/L, γ_x = Δu_x/L − θ̄_y, γ_y = Δu_y/L + θ̄_x, κ_x = Δθ_x/L,
  κ_y = Δθ_y/L, τ = Δφ/L (Δ: node 2 − node 1, θ̄ the mean of the two nodes);
* K = L Bᵀ S B with the section stiffness S = diag(EA, κGA_x, κGA_y, GJ, EI_x, EI_y);
* M = the consistent mass of linear shape functions, ρA on the translations, ρI on the tilts, ρJ on the spin.

The gyroscopic matrix of a rotor spinning at Ω about +z (Euler's equations for small tilts,
M_x = I_d θ̈_x + I_p Ω θ̇_y, M_y = I_d θ̈_y − I_p Ω θ̇_x) is G[θ_x, θ_y] = Ω P = −G[θ_y, θ_x], with P the
polar-inertia (spin–spin) block of the mass matrix: :func:`gyroscopic_matrix`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps

NODE_DOF = 6
UX, UY, UZ, TX, TY, PHI = range(NODE_DOF)


def element_matrices(length: float, section: dict) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass (12×12 each) of one element [N/m…, kg…] in the coordinates of both nodes.

    Parameters
    ----------
    length : element length [m]
    section : cross-section data of :func:`gearbox_mbs.mbs.shaft.section_properties` — ``stiffness``
        (6×6 diagonal [EA, κGA, κGA, GJ, EI, EI] in the beam frame, local x = global z, local y = global y,
        local z = −global x) [N, N·m²], ``mass_per_length`` [kg/m], ``inertia`` (3×3 ρ diag[J, I, I]) [kg·m]
    """
    L = float(length)
    s = np.diag(section["stiffness"])
    # beam frame → global: local shear y ↔ global y, local shear z ↔ global x; bending about local y
    # is about global y, about local z is about −global x (same magnitudes for circular sections)
    S = np.diag([s[0], s[2], s[1], s[3], s[5], s[4]])   # [EA, GA_x, GA_y, GJ, EI_x, EI_y]
    B = np.zeros((6, 12))
    o1, o2 = 0, NODE_DOF
    B[0, o1 + UZ], B[0, o2 + UZ] = -1.0 / L, 1.0 / L                                # ε
    B[1, o1 + UX], B[1, o2 + UX] = -1.0 / L, 1.0 / L                                # γ_x
    B[1, o1 + TY], B[1, o2 + TY] = -0.5, -0.5
    B[2, o1 + UY], B[2, o2 + UY] = -1.0 / L, 1.0 / L                                # γ_y
    B[2, o1 + TX], B[2, o2 + TX] = 0.5, 0.5
    B[3, o1 + PHI], B[3, o2 + PHI] = -1.0 / L, 1.0 / L                              # τ
    B[4, o1 + TX], B[4, o2 + TX] = -1.0 / L, 1.0 / L                                # κ_x
    B[5, o1 + TY], B[5, o2 + TY] = -1.0 / L, 1.0 / L                                # κ_y
    K = L * B.T @ S @ B
    rA = float(section["mass_per_length"])
    rJ, rI = float(section["inertia"][0, 0]), float(section["inertia"][1, 1])
    per_dof = np.array([rA, rA, rA, rI, rI, rJ])
    pair = L / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    M = np.zeros((12, 12))
    for d, m in enumerate(per_dof):
        idx = [d, NODE_DOF + d]
        M[np.ix_(idx, idx)] = m * pair
    return K, M


def shaft_matrices(z: np.ndarray, sections: list, damping_beta: float = 0.0):
    """Sparse stiffness, mass and damping of a shaft with nodes at ``z`` [m] (6 coordinates per node).

    Parameters
    ----------
    z : (n,) increasing node positions along the axis [m]
    sections : n − 1 section dicts (see :func:`element_matrices`), one per element
    damping_beta : stiffness-proportional damping D = β K [s] (the shafts' material damping)

    Returns
    -------
    K, M, D : scipy.sparse CSR (6n × 6n) [N/m, N·m/rad …], [kg, kg·m²], [N·s/m …]
    """
    z = np.asarray(z, float)
    n = len(z)
    if len(sections) != n - 1:
        raise ValueError(f"sections: {len(sections)} given, the {n} nodes need {n - 1}")
    rows, cols, kv, mv = [], [], [], []
    for e in range(n - 1):
        Ke, Me = element_matrices(z[e + 1] - z[e], sections[e])
        idx = np.arange(NODE_DOF * e, NODE_DOF * (e + 2))
        r, c = np.meshgrid(idx, idx, indexing="ij")
        rows.append(r.ravel())
        cols.append(c.ravel())
        kv.append(Ke.ravel())
        mv.append(Me.ravel())
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    shape = (NODE_DOF * n, NODE_DOF * n)
    K = sps.csr_matrix((np.concatenate(kv), (rows, cols)), shape=shape)
    M = sps.csr_matrix((np.concatenate(mv), (rows, cols)), shape=shape)
    return K, M, damping_beta * K


def gyroscopic_matrix(M, spin: np.ndarray):
    """Gyroscopic matrix G (sparse, skew) of rotors spinning about +z, in the node coordinates above.

    Parameters
    ----------
    M : (N, N) mass matrix (sparse or dense) whose spin–spin entries are the polar inertia P [kg·m²]
        (beam ρJ and rigid bodies' I_p on the nodes)
    spin : (N / 6,) spin rate Ω of each node [rad/s]

    Returns G with G[θ_x,i, θ_y,j] = Ω_i P_ij and G[θ_y,i, θ_x,j] = −Ω_i P_ij [N·m·s/rad].
    """
    M = sps.csr_matrix(M)
    n_nodes = M.shape[0] // NODE_DOF
    spin = np.asarray(spin, float)
    if spin.shape != (n_nodes,):
        raise ValueError(f"spin has shape {spin.shape}, expected ({n_nodes},): one rate per node")
    phi = NODE_DOF * np.arange(n_nodes) + PHI
    P = sps.coo_matrix(M[phi][:, phi])
    vals = spin[P.row] * P.data
    rows = np.concatenate([NODE_DOF * P.row + TX, NODE_DOF * P.row + TY])
    cols = np.concatenate([NODE_DOF * P.col + TY, NODE_DOF * P.col + TX])
    return sps.csr_matrix((np.concatenate([vals, -vals]), (rows, cols)), shape=M.shape)
