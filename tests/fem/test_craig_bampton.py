"""Craig–Bampton reduction: the fast path (one factorisation, vectorised FFRF terms) against exudyn.FEM.

The reference is independent code: ``exudyn.FEM.FEMinterface.ComputeHurtyCraigBamptonModes`` (SciPy SuperLU,
factorised twice, Python loops over the interface nodes) and ``ObjectFFRFreducedOrderInterface`` (explicit
node-wise skew matrices built in Python loops), run through ``reduce_housing(..., solver="exudyn")``.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.fem import craig_bampton as cb
from gearbox_mbs.fem import housing as fh
from gearbox_mbs.fem.tet_fe import stiffness_mass

# the fastest installed solver (what "auto" picks) in the default run, the others in the slow one
SOLVERS = [pytest.param(s, marks=() if i == 0 else pytest.mark.slow) for i, s in enumerate(cb.available_solvers())]
# what the fast path may differ from the reference by: round-off of two different factorisations and
# summation orders (measured ≈ 1e-13 relative); 1e-9 leaves room for other BLAS builds
ROUND_OFF = 1e-9


@pytest.fixture(scope="module")
def mesh():
    return fh.load_tet_mesh("coarse")


@pytest.fixture(scope="module")
def reference(mesh):
    return cb.reduce_housing(mesh, n_modes=30, cache_dir=None, solver="exudyn")


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("solver", SOLVERS)
def test_fast_path_gives_the_exudyn_reduced_model(mesh, reference, solver):
    r = cb.reduce_housing(mesh, n_modes=30, cache_dir=None, solver=solver)
    assert r.extra["solver"] == solver
    # the criterion of the task: reduced (base-clamped) frequencies within 1e-6 relative
    assert np.max(np.abs(r.f_reduced_hz / reference.f_reduced_hz - 1)) < 1e-6
    assert np.max(np.abs(r.fixed_interface_hz / reference.fixed_interface_hz - 1)) < 1e-6
    # and the matrices themselves (eigenvector signs are made reproducible in both paths)
    assert _rel(r.mode_basis, reference.mode_basis) < ROUND_OFF
    assert _rel(r.mass_reduced, reference.mass_reduced) < ROUND_OFF
    assert _rel(r.stiffness_reduced, reference.stiffness_reduced) < ROUND_OFF
    for k in cb._FFRF_TERMS:
        assert _rel(r.ffrf[k], reference.ffrf[k]) < ROUND_OFF, k
    assert r.total_mass == pytest.approx(reference.total_mass, rel=1e-12)
    assert _rel(r.inertia_local, reference.inertia_local) < 1e-12
    assert np.allclose(r.chi_u, reference.chi_u, rtol=0, atol=1e-12)     # [m]


@pytest.mark.parametrize("solver", SOLVERS)
def test_eigsh_spd_equals_scipy_shift_invert_and_full_fe_bounds_the_reduction(mesh, reference, solver):
    """The fast eigensolver on the clamped full FE model (base clamped, seats RBE2) against SciPy's own
    ``eigsh(sigma=0)`` (SuperLU inside); the reduced model is within 1 % and never softer (Rayleigh–Ritz)."""
    from scipy.sparse.linalg import eigsh
    K, M = stiffness_mass(mesh.points, mesh.tets)
    T, _ = fh.rbe2_transformation(mesh, centres=reference.interface_centres)
    Kc, Mc = (T.T @ K @ T).tocsc(), (T.T @ M @ T).tocsc()
    lam = cb.eigsh_spd(Kc, Mc, 10, solver=solver, return_eigenvectors=False)
    lam_ref = np.sort(eigsh(Kc, k=10, M=Mc, sigma=0.0, which="LM", return_eigenvectors=False))
    assert np.max(np.abs(lam / lam_ref - 1)) < 1e-9          # the same Lanczos, another factorisation
    f_full = np.sqrt(lam) / (2 * np.pi)
    f_red = reference.f_reduced_hz[:10]
    assert np.all(np.abs(f_red / f_full - 1) < 0.01)
    assert np.all(f_red >= f_full * (1 - 1e-9))


@pytest.mark.parametrize("solver", SOLVERS)
def test_spd_factor_solves_and_refuses_singular_or_indefinite_matrices(solver):
    n = 60
    lap = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr")
    x = np.random.default_rng(0).standard_normal((n, 3))
    f = cb.SPDFactor(lap, solver)          # Dirichlet Laplacian: SPD
    assert np.allclose(f.solve(lap @ x), x, rtol=0, atol=1e-10)
    assert np.allclose(f.solve(lap @ x[:, 0]), x[:, 0], rtol=0, atol=1e-10)
    free = lap.tolil()
    free[0, 0] = free[n - 1, n - 1] = 1.0   # free–free Laplacian: singular (constant null vector)
    with pytest.raises(np.linalg.LinAlgError):
        cb.SPDFactor(free.tocsr(), solver)


def test_skew_blocks_and_nodal_mass_match_their_definitions(mesh):
    from exudyn.rigidBodyUtilities import ComputeSkewMatrix
    V = np.random.default_rng(3).standard_normal((3 * 7, 4))
    assert np.array_equal(cb._skew_blocks(V), ComputeSkewMatrix(V))
    assert np.array_equal(cb._skew_blocks(V[:, :1]), ComputeSkewMatrix(V[:, 0]))
    K, M = stiffness_mass(mesh.points, mesh.tets)
    Ms = cb.nodal_mass(M)
    assert Ms is not None and cb.nodal_mass(K) is None
    # total mass = ρ V of the housing (element volumes summed independently of the assembly)
    from gearbox_mbs.fem.mesh import tet_volumes
    assert Ms.sum() == pytest.approx(7850.0 * tet_volumes(mesh.points, mesh.tets).sum(), rel=1e-12)
    # the Gram-matrix FFRF terms equal the literal definition with (3n, 3m) skew matrices
    P = np.random.default_rng(4).standard_normal((M.shape[0], 5))
    a = cb._ffrf_terms_generic(mesh.points, M, P)
    b = cb._ffrf_terms_nodal(mesh.points, Ms, P)
    for k in a:
        assert _rel(b[k], a[k]) < 1e-12, k


def test_one_notice_with_the_expected_duration_and_bad_solver_names(mesh, capsys):
    cb.reduce_housing(mesh, n_modes=4, cache_dir=None)
    lines = [ln for ln in capsys.readouterr().err.splitlines() if "Craig–Bampton reduction" in ln]
    assert len(lines) == 1 and "expect ≈" in lines[0] and f"{3 * mesh.n_nodes:,} DOF" in lines[0]
    assert cb.expected_reduction_s(183201, "superlu") > cb.expected_reduction_s(33003, "superlu") > 0
    with pytest.raises(ParameterError, match="solver"):
        cb.reduce_housing(mesh, n_modes=4, cache_dir=None, solver="mumps")
    with pytest.raises(ParameterError, match="solver"):
        cb.SPDFactor(sp.identity(3, format="csr"), "umfpack")
