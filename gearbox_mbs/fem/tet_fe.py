"""Linear (4-node) and quadratic (10-node, straight-sided) tetrahedra: stiffness and consistent mass
matrices, vectorised with scipy.sparse.

DOF order is node-wise ``[u0x, u0y, u0z, u1x, …]`` (index ``3*node + component``), the order of
``exudyn.FEM.FEMinterface``. Isotropic linear elasticity, Voigt order (xx, yy, zz, yz, xz, xy) with
engineering shear strains. 10-node node order is meshio/VTK ``tetra10``: corners 0–3, then mid-edge nodes
of edges (0,1), (1,2), (0,2), (0,3), (1,3), (2,3). The gearbox housing uses quadratic tets by default (linear
ones lock in bending). Assembly sums node-pair blocks in element order, so K and M are exactly symmetric, and
M = Ms ⊗ I₃ (scalar consistent mass times the 3×3 identity) exactly.
"""

from __future__ import annotations


import numpy as np
import scipy.sparse as sp

from gearbox_mbs.inputs.material import SEED002_STEEL, Material


def shape_gradients(points: np.ndarray, tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Constant shape-function gradients (ne, 4, 3) [1/m] and signed volumes (ne,) [m³]."""
    p = points[tets]
    X = p[:, 1:] - p[:, :1]                      # rows: edge vectors x_i − x_0
    det = np.linalg.det(X)
    G = np.transpose(np.linalg.inv(X), (0, 2, 1))  # row i−1: ∇ξ_i
    grads = np.concatenate([-G.sum(axis=1, keepdims=True), G], axis=1)
    return grads, det / 6.0


def strain_displacement(grads: np.ndarray) -> np.ndarray:
    """B matrices (ne, 6, 3k) from shape gradients (ne, k, 3): engineering strain = B · element DOFs."""
    ne, k = grads.shape[:2]
    B = np.zeros((ne, 6, 3 * k))
    for a in range(k):
        gx, gy, gz = grads[:, a, 0], grads[:, a, 1], grads[:, a, 2]
        c = 3 * a
        B[:, 0, c], B[:, 1, c + 1], B[:, 2, c + 2] = gx, gy, gz
        B[:, 3, c + 1], B[:, 3, c + 2] = gz, gy
        B[:, 4, c], B[:, 4, c + 2] = gz, gx
        B[:, 5, c], B[:, 5, c + 1] = gy, gx
    return B


def _node_pairs(tets: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sparsity of the node graph: (indptr, indices) of the unique node pairs (CSR order, sorted) and, per
    element entry (ne·k·k, element-major), the index of its pair."""
    k = tets.shape[1]
    rows = np.repeat(tets, k, axis=1).ravel()
    cols = np.tile(tets, (1, k)).ravel()
    uniq, pair = np.unique(rows * np.int64(n_nodes) + cols, return_inverse=True)
    indptr = np.searchsorted(uniq // n_nodes, np.arange(n_nodes + 1)).astype(np.int64)
    return indptr, uniq % n_nodes, uniq, pair.ravel()


def _assemble_blocks(pairs, values: np.ndarray, n_nodes: int, d: int) -> sp.csr_matrix:
    """Sum element node-pair blocks ``values`` (ne·k·k, d, d) into a (d·n, d·n) CSR matrix.

    Sums run in element order (``np.bincount``), so the exact symmetry of every element matrix carries over
    to the assembled one bit for bit.
    """
    indptr, indices, uniq, pair = pairs
    v = values.reshape(len(pair), d * d)
    data = np.empty((len(uniq), d * d))
    for c in range(d * d):
        data[:, c] = np.bincount(pair, weights=v[:, c], minlength=len(uniq))
    if d == 1:
        return sp.csr_matrix((data[:, 0], indices, indptr), shape=(n_nodes, n_nodes))
    return sp.bsr_matrix((data.reshape(-1, d, d), indices, indptr), shape=(d * n_nodes, d * n_nodes)).tocsr()


#: mid-edge nodes of a tetra10 (corner pairs)
TET10_EDGES = np.array([[0, 1], [1, 2], [0, 2], [0, 3], [1, 3], [2, 3]])
_A, _B = 0.5854101966249685, 0.1381966011250105      # 4-point rule, degree 2 (exact for K of tet10)
_QP4 = np.array([[_A, _B, _B, _B], [_B, _A, _B, _B], [_B, _B, _A, _B], [_B, _B, _B, _A]])


def _tet10_dN_dL(L: np.ndarray) -> np.ndarray:
    """(10, 4) derivatives of the tetra10 shape functions by the barycentric coordinates L (4,)."""
    d = np.zeros((10, 4))
    d[np.arange(4), np.arange(4)] = 4 * L - 1
    for e, (i, j) in enumerate(TET10_EDGES):
        d[4 + e, i], d[4 + e, j] = 4 * L[j], 4 * L[i]
    return d


def _tet10_N(L: np.ndarray) -> np.ndarray:
    """(nq, 10) tetra10 shape functions at barycentric points L (nq, 4)."""
    N = np.empty((len(L), 10))
    N[:, :4] = L * (2 * L - 1)
    N[:, 4:] = 4 * L[:, TET10_EDGES[:, 0]] * L[:, TET10_EDGES[:, 1]]
    return N


def _tet10_reference_mass() -> np.ndarray:
    """∫ N_a N_b dV / V over a straight-sided tet (Duffy-collapsed Gauss rule, exact to degree 7)."""
    g, w = np.polynomial.legendre.leggauss(5)
    g, w = 0.5 * (g + 1), 0.5 * w
    u, v, t = np.meshgrid(g, g, g, indexing="ij")
    wu, wv, wt = np.meshgrid(w, w, w, indexing="ij")
    x, y, z = u, v * (1 - u), t * (1 - u) * (1 - v)
    wq = (wu * wv * wt * (1 - u) ** 2 * (1 - v)).ravel() * 6.0   # reference volume 1/6 → ×6 per V
    L = np.c_[1 - x.ravel() - y.ravel() - z.ravel(), x.ravel(), y.ravel(), z.ravel()]
    N = _tet10_N(L)
    return np.einsum("q,qa,qb->ab", wq, N, N)


def to_quadratic(points: np.ndarray, tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Straight-sided 10-node tets from 4-node tets (mid-edge nodes shared between neighbours)."""
    tets = np.asarray(tets, dtype=np.int64)
    edges = np.sort(tets[:, TET10_EDGES].reshape(-1, 2), axis=1)
    uniq, inv = np.unique(edges, axis=0, return_inverse=True)
    mid = 0.5 * (points[uniq[:, 0]] + points[uniq[:, 1]])
    t10 = np.hstack([tets, len(points) + inv.reshape(len(tets), 6)])
    return np.vstack([points, mid]), t10


def stiffness_mass(points: np.ndarray, tets: np.ndarray, material: Material = SEED002_STEEL
                   ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Assemble global stiffness K [N/m] and consistent mass M [kg] of 4- or 10-node tetrahedra.

    Parameters
    ----------
    points : (n, 3) node coordinates [m]
    tets : (ne, 4) or (ne, 10) positively oriented tetrahedra (10-node: straight-sided)
    material : elastic constants and density

    Returns
    -------
    K, M : (3n, 3n) symmetric CSR matrices
    """
    points = np.asarray(points, dtype=float)
    tets = np.asarray(tets, dtype=np.int64)
    grads, vol = shape_gradients(points, tets[:, :4])
    if np.any(vol <= 0):
        raise ValueError(f"{int(np.sum(vol <= 0))} tetrahedra have non-positive volume")
    D = material.elasticity()
    k = tets.shape[1]
    if k == 4:
        B = strain_displacement(grads)
        ke = np.einsum("e,eki,kl,elj->eij", vol, B, D, B, optimize=True)
        m_ref = (np.ones((4, 4)) + np.eye(4)) / 20.0     # ∫ N_a N_b dV / V for linear tets
    elif k == 10:
        ke = np.zeros((len(tets), 30, 30))
        for L in _QP4:
            B = strain_displacement(np.einsum("ak,ekx->eax", _tet10_dN_dL(L), grads))
            ke += np.einsum("e,eki,kl,elj->eij", vol / 4.0, B, D, B, optimize=True)
        m_ref = _tet10_reference_mass()
    else:
        raise ValueError(f"tets must have 4 or 10 nodes per element, got {k}")
    ke = 0.5 * (ke + ke.transpose(0, 2, 1))             # exactly symmetric element matrices ...
    m_ref = 0.5 * (m_ref + m_ref.T)
    n = len(points)
    pairs = _node_pairs(tets, n)                        # ... give exactly symmetric sums (element order)
    blocks = ke.reshape(len(tets), k, 3, k, 3).transpose(0, 1, 3, 2, 4)
    K = _assemble_blocks(pairs, blocks, n, 3)
    K.eliminate_zeros()                                 # exact zeros inside the 3×3 node blocks
    Ms = _assemble_blocks(pairs, (material.density * vol)[:, None, None] * m_ref[None], n, 1)
    M = sp.kron(Ms, sp.identity(3), format="csr")      # consistent mass: scalar mass ⊗ I₃
    return K, M


def element_stresses(points, tets, u, material: Material = SEED002_STEEL) -> np.ndarray:
    """Constant stress (ne, 6) [Pa] per linear element from nodal displacements ``u`` (3n,) [m]."""
    tets = np.asarray(tets)[:, :4]
    grads, _ = shape_gradients(np.asarray(points, float), tets)
    B = strain_displacement(grads)
    ue = np.asarray(u)[(3 * tets[:, :, None] + np.arange(3)).reshape(len(tets), 12)]
    return np.einsum("kl,elj,ej->ek", material.elasticity(), B, ue)


def rigid_body_modes(points: np.ndarray, centre=None) -> np.ndarray:
    """(3n, 6) nodal displacements of unit translations x, y, z and small rotations about x, y, z."""
    p = np.asarray(points, float)
    c = p.mean(axis=0) if centre is None else np.asarray(centre, float)
    r = p - c
    n = len(p)
    R = np.zeros((n, 3, 6))
    R[:, 0, 0] = R[:, 1, 1] = R[:, 2, 2] = 1.0
    # θ × r for θ = e_x, e_y, e_z
    R[:, 1, 3], R[:, 2, 3] = -r[:, 2], r[:, 1]
    R[:, 0, 4], R[:, 2, 4] = r[:, 2], -r[:, 0]
    R[:, 0, 5], R[:, 1, 5] = -r[:, 1], r[:, 0]
    return R.reshape(3 * n, 6)
