"""Shaft discretisation: node placement, beam cross-section data and the beams' damping force (pure numpy, no
Exudyn here)."""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sps

from gearbox_mbs.fem.shaft_fe import shaft_matrices
from gearbox_mbs.inputs.train import Shaft, ShaftSegment

#: Euler parameters of the node reference rotation that maps the beam axis (local x) onto global z
#: (rotation by −90° about y): R e_x = e_z, R e_y = e_y, R e_z = −e_x.
P_REF_Z = np.array([math.cos(-math.pi / 4), 0.0, math.sin(-math.pi / 4), 0.0])


def section_properties(seg: ShaftSegment, shaft: Shaft) -> dict:
    """Cross-section data of a (hollow) circular segment for a geometrically exact beam along local x.

    Returns ``stiffness`` (6×6 diag [EA, κGA, κGA, GJ, EI, EI]), ``mass_per_length`` [kg/m], ``inertia``
    (3×3 ρ diag[J, I, I]) [kg·m], ``area`` [m²], ``I`` [m⁴] (the shaft's damping β K is built from the
    stiffness where it is applied: :func:`gearbox_mbs.fem.shaft_fe.shaft_matrices`, :class:`ShaftDamping`).
    """
    mat = shaft.material
    do, di = seg.outer_diameter, seg.inner_diameter
    area = math.pi / 4 * (do**2 - di**2)
    I = math.pi / 64 * (do**4 - di**4)
    J = 2 * I
    nu = mat.poisson_ratio
    if shaft.shear_coefficient is not None:
        kappa = shaft.shear_coefficient
    else:
        # Cowper (1966) for a hollow circle, m = d_i/d_o (reduces to 6(1+ν)/(7+6ν) for a solid one)
        m = di / do
        f = (1 + m * m) ** 2
        kappa = 6 * (1 + nu) * f / ((7 + 6 * nu) * f + (20 + 12 * nu) * m * m)
    E = mat.youngs_modulus
    G = E / (2 * (1 + nu))
    K = np.diag([E * area, kappa * G * area, kappa * G * area, G * J, E * I, E * I])
    rho = mat.density
    return dict(stiffness=K, mass_per_length=rho * area, inertia=rho * np.diag([J, I, I]), area=area, I=I,
                kappa=kappa)


def node_positions(shaft: Shaft, required_z) -> np.ndarray:
    """Axial node positions [m]: ``shaft.n_elements`` elements with a node at every required position.

    The intervals between consecutive key points (shaft ends, segment steps, ``required_z``) receive
    elements in proportion to their length (at least one each) so that the total is ``n_elements``
    (or the number of intervals, if larger).
    """
    keys = {round(shaft.z_start, 12), round(shaft.z_end, 12)}
    for s in shaft.segments:
        keys.add(round(s.z_start, 12))
        keys.add(round(s.z_end, 12))
    for z in required_z:
        keys.add(round(float(z), 12))
    keys = np.array(sorted(keys))
    # merge keys closer than 1 µm
    k2 = [keys[0]]
    for z in keys[1:]:
        if z - k2[-1] > 1e-6:
            k2.append(z)
    keys = np.array(k2)
    lengths = np.diff(keys)
    n_int = len(lengths)
    n_total = max(shaft.n_elements, n_int)
    share = lengths / lengths.sum() * n_total
    counts = np.maximum(1, np.floor(share).astype(int))
    while counts.sum() < n_total:                      # largest remaining element length gets one more
        counts[np.argmax(lengths / counts)] += 1
    while counts.sum() > n_total:
        cand = np.where(counts > 1)[0]
        counts[cand[np.argmin(lengths[cand] / counts[cand])]] -= 1
    z = [keys[0]]
    for i in range(n_int):
        z.extend(np.linspace(keys[i], keys[i + 1], counts[i] + 1)[1:])
    return np.array(z)


def nearest_node(z_nodes: np.ndarray, z: float) -> int:
    """Index of the node at axial position ``z`` [m] (must be a node within 1 µm)."""
    i = int(np.argmin(np.abs(z_nodes - z)))
    if abs(z_nodes[i] - z) > 1e-6:
        raise ValueError(f"no shaft node at z = {z} m (nearest {z_nodes[i]} m)")
    return i


def _ep_g(p: np.ndarray) -> np.ndarray:
    """(n, 3, 4) matrices G of Euler parameters ``p`` (n, 4): global angular velocity ω = G ṗ."""
    p0, p1, p2, p3 = p.T
    return 2.0 * np.stack([np.stack([-p1, p0, -p3, p2], -1), np.stack([-p2, p3, p0, -p1], -1),
                           np.stack([-p3, -p2, p1, p0], -1)], 1)


class ShaftDamping:
    """Stiffness-proportional damping D = β K of a shaft's beams as a force on its nodes' coordinates.

    Exudyn 1.13.6's ``ObjectBeamGeometricallyExact`` ignores ``BeamSection.dampingMatrix``
    (validation/exudyn_beam_damping.py), so the nonlinear formulation applies the damping here: the linear FE
    rotor matrix K of the same elements (:func:`gearbox_mbs.fem.shaft_fe.shaft_matrices`, axis along global z)
    acts on the nodes' global velocities and angular velocities, F = −β K [v; ω] — the damping the linear
    formulation holds (β K on its inertial coordinates), zero for every rigid motion of the shaft including
    its spin. Node coordinates as ``NodeRigidBodyEP`` (position 3, Euler parameters 4, relative to the reference
    ``p_ref``); the torques enter the Euler-parameter equations as Gᵀ M (ω = G ṗ).

    Parameters
    ----------
    z : (n,) node positions along the axis [m]; sections : the n − 1 element sections
        (:func:`section_properties`); beta : β [s]; p_ref : (4,) reference Euler parameters of the nodes
    """

    def __init__(self, z, sections, beta: float, p_ref=None):
        self.n = n = len(z)
        self.beta = float(beta)
        self.D = shaft_matrices(np.asarray(z, float), list(sections), self.beta)[2].tocsr()
        self.p_ref = np.asarray(P_REF_Z if p_ref is None else p_ref, float)
        # D as its nonzero 6 × 6 node blocks (i, j), and the fixed CSR pattern of the 7 × 7 blocks Aᵢᵀ Dᵢⱼ Aⱼ of
        # the Jacobian: the Jacobian fills the data array only
        coo = self.D.tocoo()
        code, block = np.unique((coo.row // 6) * n + coo.col // 6, return_inverse=True)
        self._bi, self._bj = code // n, code % n
        self._d_blocks = np.zeros((code.size, 6, 6))                          # (blocks, 6, 6)
        self._d_blocks[block, coo.row % 6, coo.col % 6] = coo.data
        # entries that vanish for every orientation (D's zero sub-blocks) are left out: evaluated at random
        # Euler parameters, a structural zero is an exact 0.0
        p = np.random.default_rng(0).normal(size=(n, 4))
        kept = np.flatnonzero(self._blocks(p / np.linalg.norm(p, axis=1, keepdims=True)).ravel())
        k, a, b = np.unravel_index(kept, (self._bi.size, 7, 7))
        pattern = sps.csr_matrix((np.arange(1, kept.size + 1, dtype=float), (7 * self._bi[k] + a, 7 * self._bj[k] + b)),
                                 shape=(7 * n, 7 * n))
        self._j_indptr, self._j_indices = pattern.indptr, pattern.indices
        self._j_entries = kept[pattern.data.astype(np.int64) - 1]    # CSR position → flat block entry

    def _blocks(self, p) -> np.ndarray:
        """(blocks, 7, 7) Aᵢᵀ Dᵢⱼ Aⱼ of the Euler parameters ``p`` (n, 4) of the nodes, A = diag(I₃, G)."""
        A = np.zeros((self.n, 6, 7))
        A[:, :3, :3] = np.eye(3)
        A[:, 3:, 3:] = _ep_g(p)
        return np.matmul(np.matmul(A[self._bi].transpose(0, 2, 1), self._d_blocks), A[self._bj])

    def _ep(self, q):
        return (self.p_ref[None, :] + np.asarray(q, float).reshape(self.n, 7)[:, 3:]).T

    def force(self, t, q, q_t) -> np.ndarray:
        """Generalised damping force on the 7 n node coordinates [N, N·m per unit Euler parameter] (compiled:
        :func:`gearbox_mbs.mbs.shaft_kernel.shaft_damping_force`)."""
        from gearbox_mbs.mbs.shaft_kernel import shaft_damping_force

        out = np.empty(7 * self.n)
        D = self.D
        shaft_damping_force(np.asarray(q, float), np.asarray(q_t, float), self.p_ref, D.indptr, D.indices, D.data,
                            out)
        return out

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        """f_qt ∂(−Q)/∂q̇ = f_qt Aᵀ D A (A = diag(I₃, G) per node), sparse; the dependence of G on q is left
        out (a modified-Newton Jacobian; the force itself is exact)."""
        data = f_qt * self._blocks(self._ep(q).T).ravel()[self._j_entries]
        return sps.csr_matrix((data, self._j_indices.copy(), self._j_indptr.copy()), shape=(7 * self.n, 7 * self.n))
