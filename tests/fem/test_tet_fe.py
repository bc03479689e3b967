"""Tetrahedral elements: patch test, rigid-body modes, mass, slender cantilever vs beam theory."""

import numpy as np
import pytest
import scipy.sparse.linalg as sla

from gearbox_mbs.fem import tet_fe
from gearbox_mbs.fem.mesh import tet_volumes
from gearbox_mbs.inputs.material import Material

STEEL = Material(200e9, 0.285, 7850.0)


def box_mesh(L, b, h, nx, ny, nz, jitter=0.0, seed=0):
    """Structured box [0,L]×[0,b]×[0,h] split into 6 tets per hex; interior nodes jittered [fraction of h]."""
    x, y, z = np.linspace(0, L, nx + 1), np.linspace(0, b, ny + 1), np.linspace(0, h, nz + 1)
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    pts = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    idx = lambda i, j, k: (i * (ny + 1) + j) * (nz + 1) + k  # noqa: E731
    i, j, k = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"))
    c = np.array([idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
                  idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1), idx(i, j + 1, k + 1)]).T
    tets = np.vstack([c[:, t] for t in ([0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6],
                                        [0, 4, 5, 6], [0, 5, 1, 6])])
    if jitter:
        rng = np.random.default_rng(seed)
        inner = ~(np.isclose(pts, 0) | np.isclose(pts, [L, b, h])).any(axis=1)
        pts[inner] += jitter * min(L / nx, b / ny, h / nz) * rng.uniform(-1, 1, (inner.sum(), 3))
    neg = tet_volumes(pts, tets) < 0
    tets[neg] = tets[neg][:, [0, 2, 1, 3]]
    return pts, tets


def fe_box(order, *box, **kw):
    """:func:`box_mesh` (arguments ``box``, ``kw``) in tet4 or tet10 (``order`` 4 | 10) with its steel K, M."""
    pts, tets = box_mesh(*box, **kw)
    if order == 10:
        pts, tets = tet_fe.to_quadratic(pts, tets)
    K, M = tet_fe.stiffness_mass(pts, tets, STEEL)
    return pts, tets, K, M


def _solve_with_prescribed(K, f, fixed_dofs, u_fixed):
    n = K.shape[0]
    free = np.setdiff1d(np.arange(n), fixed_dofs)
    u = np.zeros(n)
    u[fixed_dofs] = u_fixed
    rhs = f[free] - K[free][:, fixed_dofs] @ u_fixed
    u[free] = sla.spsolve(K[free][:, free].tocsc(), rhs)
    return u


@pytest.mark.parametrize("order", [4, 10])
def test_patch_test_linear_field_is_reproduced_exactly(order):
    """Linear displacement on the boundary of a distorted patch → the same linear field inside, uniform stress."""
    pts, tets, K, _ = fe_box(order, 1.0, 1.0, 1.0, 3, 3, 3, jitter=0.3, seed=7)
    A = np.array([[1.0, 0.3, -0.2], [0.1, -0.5, 0.4], [0.2, 0.0, 0.7]]) * 1e-3
    u_exact = (pts @ A.T + np.array([1e-4, -2e-4, 3e-4])).ravel()
    bnd = np.flatnonzero((np.isclose(pts, 0) | np.isclose(pts, 1)).any(axis=1))
    dofs = (3 * bnd[:, None] + np.arange(3)).ravel()
    u = _solve_with_prescribed(K, np.zeros(K.shape[0]), dofs, u_exact[dofs])
    # 1e-12 of the 1e-3 strain field: round-off only (the patch test is passed exactly, not approximately)
    assert np.max(np.abs(u - u_exact)) < 1e-12
    if order == 4:
        eps = np.array([A[0, 0], A[1, 1], A[2, 2], A[1, 2] + A[2, 1], A[0, 2] + A[2, 0], A[0, 1] + A[1, 0]])
        sig = tet_fe.element_stresses(pts, tets, u, STEEL)
        assert np.max(np.abs(sig - STEEL.elasticity() @ eps)) < 1e-3   # [Pa] vs stresses of ~1e8 Pa


@pytest.mark.slow      # ≈ 7 s under load: outside the default suite's budget, run in CI's selection
@pytest.mark.parametrize("order", [4, 10])
def test_free_body_has_six_rigid_body_modes_and_exact_mass(order):
    pts, tets, K, M = fe_box(order, 0.6, 0.3, 0.2, 4, 3, 2, jitter=0.25, seed=3)
    R = tet_fe.rigid_body_modes(pts)
    # K annihilates rigid motions (relative to ‖K‖: round-off)
    assert np.max(np.abs(K @ R)) < 1e-12 * abs(K).max()
    # translational mass = ρ V for every direction
    assert np.allclose(np.diag(R[:, :3].T @ M @ R[:, :3]), 7850.0 * 0.6 * 0.3 * 0.2, rtol=1e-12)
    from scipy.linalg import eigh
    lam = eigh(K.toarray(), M.toarray(), eigvals_only=True, subset_by_index=[0, 7])
    w = np.sqrt(np.abs(lam))
    # six zero modes: |ω| below 1e-4 of the first elastic one
    assert np.all(w[:6] < 1e-4 * w[6]) and w[6] > 0


def _cantilever_tip(n, order):
    L, b, h, F = 1.0, 0.05, 0.05, 1000.0
    pts, tets, K, M = fe_box(order, L, b, h, (20 if order == 4 else 10) * n, n, n)
    fixed = np.flatnonzero(np.isclose(pts[:, 0], 0))
    tip = np.flatnonzero(np.isclose(pts[:, 0], L))
    f = np.zeros(K.shape[0])
    f[3 * tip + 2] = F / len(tip)
    dofs = (3 * fixed[:, None] + np.arange(3)).ravel()
    u = _solve_with_prescribed(K, f, dofs, np.zeros(len(dofs)))
    free = np.setdiff1d(np.arange(K.shape[0]), dofs)
    lam = sla.eigsh(K[free][:, free].tocsc(), k=1, M=M[free][:, free].tocsc(), sigma=0, which="LM",
                    return_eigenvectors=False)
    return u[3 * tip + 2].mean(), np.sqrt(lam[0]) / (2 * np.pi)


def _timoshenko(L=1.0, b=0.05, h=0.05, F=1000.0, E=200e9, nu=0.285, rho=7850.0):
    I, A, G = b * h ** 3 / 12, b * h, E / (2 * (1 + nu))
    kappa = 10 * (1 + nu) / (12 + 11 * nu)          # rectangular section (Cowper)
    tip = F * L ** 3 / (3 * E * I) + F * L / (kappa * G * A)
    f1 = 1.875104 ** 2 / (2 * np.pi) * np.sqrt(E * I / (rho * A * L ** 4))  # Euler–Bernoulli (L/h = 20)
    return tip, f1


def test_slender_cantilever_quadratic_tets_match_beam_theory():
    """L/h = 20 tet10 cantilever: tip deflection and first bending frequency vs beam theory."""
    tip_ref, f_ref = _timoshenko()
    tip, f1 = _cantilever_tip(2, 10)
    # 1.5 %: 3-D clamping (Poisson restraint at the wall) and the nodal tip-load distribution are not in
    # beam theory; measured 0.77 % here
    assert tip == pytest.approx(tip_ref, rel=0.015)
    # 1.5 %: Euler–Bernoulli ignores shear and rotary inertia (≈ 0.3 % at L/h = 20) plus the same 3-D effects
    assert f1 == pytest.approx(f_ref, rel=0.015)


def test_slender_cantilever_linear_tets_converge_to_beam_theory():
    """Linear tets lock in bending; refining must approach beam theory at better than first order."""
    tip_ref, _ = _timoshenko()
    err = [1 - _cantilever_tip(n, 4)[0] / tip_ref for n in (1, 2, 4)]
    assert err[0] > err[1] > err[2] > 0            # stiff from above, monotone
    assert err[1] / err[2] > 2.0                   # halving h more than halves the error
