"""Craig–Bampton (Hurty–Craig–Bampton) reduction of the housing, as ``exudyn.FEM.FEMinterface`` defines it.

Rigid (RBE2) interfaces: the mounting base first (it becomes the reference frame of the floating-frame
body, so its six rigid-body static modes are dropped and the reduced model is the housing *clamped at its
base*), then one interface per bearing seat (6 static modes each), plus ``n_modes`` fixed-interface normal
modes. The reduced data, including the constant floating-frame (FFRF) inertia terms Exudyn's
``ObjectFFRFreducedOrder`` needs, are cached in an ``.npz`` keyed by mesh content hash + settings
(no pickles).

The computation is Exudyn's algorithm with the clamped stiffness K_ii factorised once — by PARDISO,
supernodal CHOLMOD or SuperLU, whichever is installed (:class:`SPDFactor`) — for both the shift-invert
Lanczos and the static modes, and the FFRF terms without Python loops over nodes (61k-node tet10 housing:
minutes instead of ≈ 15 min; validation/housing.md "Reduction time"). ``solver="exudyn"`` runs
``exudyn.FEM`` itself (the reference of the tests).
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from gearbox_mbs.blas import serial_blas
from gearbox_mbs.cache import folder, load_verified, USER_CACHE
from gearbox_mbs.errors import check_choice, check_int, ParameterError
from gearbox_mbs.fem.mesh import BASE_NAME, SEAT_NAMES, surface_node_weights, TetMesh, to_quadratic_mesh
from gearbox_mbs.fem.tet_fe import stiffness_mass
from gearbox_mbs.inputs.material import Material, SEED002_STEEL
from gearbox_mbs.io import load_npz, save_npz_atomic

CACHE_VERSION = 1
DEFAULT_CACHE_DIR = USER_CACHE   # ``housing/`` of the per-user cache folder, looked up per call (gearbox_mbs.cache)

#: arrays of the FFRF reduced-order object (names as in exudyn.FEM.ObjectFFRFreducedOrderInterface)
_FFRF_TERMS = ("mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi",
               "mXRefTildePsiTilde")


@dataclass(frozen=True)
class ReducedHousing:
    """A Craig–Bampton-reduced housing, clamped at its base interface when the frame is fixed.

    Attributes
    ----------
    points : (n, 3) FE node coordinates [m]; tets : (ne, 4) tetrahedra; surface : (nf, 3) surface triangles
    interface_names : interface names, base first
    interface_nodes : name → node indices; interface_weights : name → area weights (sum 1)
    interface_centres : name → (3,) weighted centre [m] (the seat centre on the shaft axis)
    mode_basis : (3n, m) static (RBE2) + fixed-interface modes [m per modal unit]
    fixed_interface_hz : fixed-interface normal-mode frequencies [Hz]
    mass_reduced, stiffness_reduced : (m, m) Ψᵀ M Ψ [kg], Ψᵀ K Ψ [N/m]
    f_reduced_hz : eigenfrequencies of the reduced, base-clamped model [Hz] (ascending)
    total_mass [kg], inertia_local (3, 3) [kg m²] about the origin, chi_u (3,) centre of mass [m]
    ffrf : the constant FFRF mass terms (name → array) for ``ObjectFFRFreducedOrder``
    n_static : number of static (interface) modes; n_modes : fixed-interface modes
    mesh_hash : sha256 of the mesh content; settings : reduction settings (material, n_modes, order)
    reduction_s : wall time of the reduction when it was computed [s]; cached : loaded from cache
    cache_file : the ``.npz`` it lives in (or ``""``)
    """

    points: np.ndarray
    tets: np.ndarray
    surface: np.ndarray
    interface_names: tuple
    interface_nodes: dict
    interface_weights: dict
    interface_centres: dict
    mode_basis: np.ndarray
    fixed_interface_hz: np.ndarray
    mass_reduced: np.ndarray
    stiffness_reduced: np.ndarray
    f_reduced_hz: np.ndarray
    total_mass: float
    inertia_local: np.ndarray
    chi_u: np.ndarray
    ffrf: dict
    n_static: int
    n_modes: int
    mesh_hash: str
    settings: dict
    reduction_s: float = 0.0
    cached: bool = False
    cache_file: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        return int(len(self.points))

    @property
    def n_tets(self) -> int:
        return int(len(self.tets))

    @property
    def seat_names(self) -> tuple:
        return tuple(self.interface_names[1:])

    def nodal_displacement(self, q: np.ndarray) -> np.ndarray:
        """(n, 3) nodal displacements [m] for modal coordinates ``q`` (m,) relative to the frame."""
        return (self.mode_basis @ np.asarray(q, float)).reshape(-1, 3)


def _cache_key(mesh_hash: str, settings: dict) -> str:
    s = json.dumps({"mesh": mesh_hash, "settings": settings, "version": CACHE_VERSION}, sort_keys=True)
    return hashlib.sha256(s.encode()).hexdigest()[:20]


def _reduced_eigen_hz(Kr, Mr) -> np.ndarray:
    from scipy.linalg import eigh
    lam = eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)
    return np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)


# --- sparse symmetric positive definite solves -------------------------------------------------------------

#: sparse direct solvers of :class:`SPDFactor`, in the order ``"auto"`` tries them: PARDISO (``pypardiso``,
#: MKL), supernodal CHOLMOD (``cvxopt.cholmod``), then SciPy's SuperLU (always there, slowest)
SOLVERS = ("pardiso", "cholmod", "superlu")
#: ``solver`` values of :func:`reduce_housing`: ``"exudyn"`` is ``exudyn.FEM``'s own routine (the reference)
REDUCTION_SOLVERS = ("auto", *SOLVERS, "exudyn")


def _importable(solver: str) -> bool:
    import importlib.util
    module = {"pardiso": "pypardiso", "cholmod": "cvxopt", "superlu": "scipy"}[solver]
    if importlib.util.find_spec(module) is None:
        return False
    if solver == "pardiso":                       # the wheel needs MKL's runtime library
        try:
            import pypardiso
            pypardiso.PyPardisoSolver()
        except (ImportError, OSError):
            return False
    return True


def available_solvers() -> tuple:
    """The sparse solvers of :data:`SOLVERS` that import here, fastest first (``"superlu"`` always)."""
    return tuple(s for s in SOLVERS if _importable(s))


def resolve_solver(solver: str = "auto") -> str:
    """The solver ``"auto"`` stands for (the first of :func:`available_solvers`), or ``solver`` checked."""
    solver = check_choice("solver", solver, ("auto", *SOLVERS))
    if solver == "auto":
        return available_solvers()[0]
    if not _importable(solver):
        raise ParameterError("solver", solver, f"is not installed here; available: {', '.join(available_solvers())}")
    return solver


class SPDFactor:
    """One factorisation of a sparse symmetric positive definite matrix, reused for every solve.

    Parameters
    ----------
    A : (n, n) sparse symmetric positive definite matrix (only one triangle is read by PARDISO/CHOLMOD)
    solver : ``"auto"`` or one of :data:`SOLVERS`

    Attributes
    ----------
    solver : the solver used; factor_s : wall time of the factorisation [s]; n_solves : solves so far
    on_solve : optional callable(n_solves) called after each solve (progress display)
    """

    on_solve = None

    def __init__(self, A, solver: str = "auto"):
        import scipy.sparse as sp
        self.solver = resolve_solver(solver)
        self.n = A.shape[0]
        self.n_solves = 0
        t0 = time.perf_counter()
        if self.solver == "pardiso":
            import pypardiso
            self._U = sp.triu(A, format="csr")
            self._U.sort_indices()
            self._ps = pypardiso.PyPardisoSolver(mtype=2)          # real symmetric positive definite
            # own settings (iparm 1): METIS ordering, no scaling/matching (SPD), parallel forward/backward
            # solve, and no iterative refinement — the default's two refinement steps triple every solve
            for i, v in ((1, 1), (2, 2), (8, 0), (11, 0), (13, 0), (25, 2)):
                self._ps.set_iparm(i, v)
            from pypardiso.pardiso_wrapper import PyPardisoError
            try:
                self._ps.factorize(self._U)
            except PyPardisoError as e:
                raise np.linalg.LinAlgError(f"matrix not positive definite (PARDISO error {e.value})") from None
        elif self.solver == "cholmod":
            from cvxopt import cholmod, spmatrix
            L = sp.tril(A, format="coo")
            self._A = spmatrix(L.data, L.row.astype(np.int64), L.col.astype(np.int64), size=A.shape)
            saved = dict(cholmod.options)
            cholmod.options["supernodal"] = 2                     # supernodal always
            try:
                self._F = cholmod.symbolic(self._A, uplo="L")
                cholmod.numeric(self._A, self._F)
            except ArithmeticError:
                raise np.linalg.LinAlgError("matrix not positive definite (CHOLMOD)") from None
            finally:
                cholmod.options.clear()
                cholmod.options.update(saved)
        else:
            from scipy.sparse.linalg import splu
            try:    # symmetric ordering, no pivoting (safe for SPD): ≈ 2–5× faster than the COLAMD default
                self._lu = splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                options={"SymmetricMode": True})
            except RuntimeError as e:
                raise np.linalg.LinAlgError(f"matrix singular (SuperLU: {e})") from None
        self.factor_s = time.perf_counter() - t0
        # a (nearly) singular matrix can factorise without complaint (tiny pivots): check one solve
        b = np.random.default_rng(1).standard_normal(self.n)
        x = self.solve(b)
        self.n_solves = 0
        residual = np.linalg.norm(A @ x - b) / np.linalg.norm(b)
        if not residual <= 1e-6:
            raise np.linalg.LinAlgError(f"matrix singular: relative residual {residual:.1e} of a test solve")

    def free(self):
        """Release the factorisation now (PARDISO keeps it in MKL's memory until told: ≈ 0.6 GB for the
        61k-node tet10 housing; the others are freed with the object)."""
        ps = self.__dict__.pop("_ps", None)
        if ps is not None:
            ps.free_memory(everything=True)

    def __del__(self):
        self.free()

    def solve(self, B: np.ndarray) -> np.ndarray:
        """A⁻¹ B for B of shape (n,) or (n, k)."""
        B = np.asarray(B, dtype=float)
        if self.solver == "pardiso":
            X = self._ps.solve(self._U, B)
        elif self.solver == "cholmod":
            from cvxopt import cholmod, matrix
            X = matrix(np.asfortranarray(B.reshape(self.n, -1)))
            cholmod.solve(self._F, X)
            X = np.array(X).reshape(B.shape)
        else:
            X = self._lu.solve(B)
        self.n_solves += 1
        if self.on_solve is not None:
            self.on_solve(self.n_solves)
        return X


def eigsh_shift_invert(K, M, k: int, factor: SPDFactor, sigma: float = 0.0):
    """The ``k`` eigenpairs of K x = λ M x nearest ``sigma`` (ARPACK shift-invert, as ``eigsh(sigma=…)``).

    Parameters
    ----------
    K, M : (n, n) sparse symmetric stiffness [N/m] and mass [kg] matrices
    k : number of eigenpairs [-]
    factor : :class:`SPDFactor` of K − sigma M (the shift-invert operator; reused, not refactored)
    sigma : shift [rad²/s²]

    Returns
    -------
    lam : (k,) eigenvalues ω² [rad²/s²]; V : (n, k) M-orthonormal eigenvectors
    """
    from scipy.sparse.linalg import LinearOperator, eigsh
    op = LinearOperator(K.shape, matvec=factor.solve, dtype=float)
    return eigsh(K, k=k, M=M, sigma=sigma, which="LM", mode="normal", OPinv=op)


def eigsh_spd(K, M, k: int, sigma: float = 0.0, solver: str = "auto", return_eigenvectors: bool = True):
    """Like ``scipy.sparse.linalg.eigsh(K, k, M, sigma=sigma)`` with the fastest installed factorisation.

    K − sigma M must be positive definite (a clamped structure with sigma ≤ 0, or a free one with sigma < 0).
    Returns ``lam`` [rad²/s²] (ascending) and, if asked, ``V`` (n, k).
    """
    import scipy.sparse as sp
    with serial_blas():
        factor = SPDFactor(sp.csr_matrix(K - sigma * M) if sigma else sp.csr_matrix(K), solver)
        lam, V = eigsh_shift_invert(K, M, k, factor, sigma)
        factor.free()
    order = np.argsort(lam)
    return (lam[order], V[:, order]) if return_eigenvectors else lam[order]


def _skew_blocks(V: np.ndarray) -> np.ndarray:
    """(3n, 3c) node-wise skew matrices of the columns of V (3n, c): block (i, k) = skew(V[3i:3i+3, k]).

    The same as ``exudyn.rigidBodyUtilities.ComputeSkewMatrix`` (which loops in Python over nodes and columns).
    """
    n3, c = V.shape
    v = V.reshape(n3 // 3, 3, c)
    S = np.zeros((n3 // 3, 3, c, 3))
    S[:, 0, :, 1], S[:, 0, :, 2] = -v[:, 2], v[:, 1]
    S[:, 1, :, 0], S[:, 1, :, 2] = v[:, 2], -v[:, 0]
    S[:, 2, :, 0], S[:, 2, :, 1] = -v[:, 1], v[:, 0]
    return S.reshape(n3, 3 * c)


def _orient(V: np.ndarray) -> np.ndarray:
    """Eigenvector columns with a reproducible sign: positive projection on a fixed pseudo-random vector.

    (ARPACK starts from a random vector, so the signs differ between runs and solvers; a tie, projection
    ≈ 0, has probability ≈ machine epsilon, unlike a largest-entry rule on a symmetric mesh.)
    """
    g = np.random.default_rng(20240229).standard_normal(V.shape[0])
    s = np.sign(g @ V)
    s[s == 0] = 1.0
    return V * s


def _round_small(A: np.ndarray, rel: float = 1e-13) -> np.ndarray:
    """Entries below rel·max|A| set to 0 (``exudyn.advancedUtilities.RoundMatrix`` as Exudyn applies it)."""
    A = np.array(A, dtype=float)
    A[np.abs(A) < rel * np.abs(A).max()] = 0.0
    return A


#: Levi-Civita symbol ε_abc
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


def nodal_mass(M):
    """The scalar mass matrix Ms (n, n) if M = Ms ⊗ I₃ in node-wise DOF order (the consistent mass of an
    isotropic solid, as :func:`~gearbox_mbs.fem.tet_fe.stiffness_mass` builds it), else ``None``."""
    import scipy.sparse as sp
    M = sp.csr_matrix(M)
    if M.shape[0] % 3:
        return None
    Ms = M[0::3][:, 0::3].tocsr()
    Mk = sp.kron(Ms, sp.identity(3), format="csr")
    for A in (M, Mk):
        A.sort_indices()
    same = (Mk.nnz == M.nnz and np.array_equal(Mk.indptr, M.indptr) and np.array_equal(Mk.indices, M.indices)
            and np.allclose(Mk.data, M.data, rtol=1e-14, atol=0.0))
    return Ms if same else None


def ffrf_terms(points: np.ndarray, M, Psi: np.ndarray) -> dict:
    """Ψᵀ M Ψ and the constant mass terms of ``ObjectFFRFreducedOrder`` (as
    ``exudyn.FEM.ObjectFFRFreducedOrderInterface`` computes them, without its Python loops over nodes).

    Parameters
    ----------
    points : (n, 3) node reference positions [m]; M : (3n, 3n) sparse mass matrix [kg]
    Psi : (3n, m) mode basis

    Returns
    -------
    dict with ``mass_reduced`` = Ψᵀ M Ψ [kg], ``total_mass`` [kg], ``inertia_local`` (3, 3) [kg m²] about
    the origin, ``chi_u`` (3,) [m] and the arrays of :data:`_FFRF_TERMS`
    """
    X = np.asarray(points, float)
    Ms = nodal_mass(M)
    return _ffrf_terms_generic(X, M, Psi) if Ms is None else _ffrf_terms_nodal(X, Ms, Psi)


def _ffrf_terms_generic(X, M, Psi) -> dict:
    """:func:`ffrf_terms` for any M: the node-wise skew matrices (3n, 3m) and M times them."""
    x_ref = X.ravel()
    x_tilde = _skew_blocks(x_ref[:, None])                     # (3n, 3)
    psi_tilde = _skew_blocks(Psi)                              # (3n, 3m)
    phit = np.tile(np.eye(3), (len(X), 1))                     # (3n, 3) rigid translations
    m_phit, m_x, m_psi, m_psi_tilde = (M @ phit, M @ x_tilde, M @ Psi, M @ psi_tilde)
    total_mass = float(phit[:, 0] @ m_phit[:, 0])
    return {"mass_reduced": Psi.T @ m_psi, "total_mass": total_mass, "inertia_local": x_tilde.T @ m_x,
            "chi_u": phit.T @ (M @ x_ref) / total_mass,
            "mPsiTildePsi": psi_tilde.T @ m_psi, "mPsiTildePsiTilde": psi_tilde.T @ m_psi_tilde,
            "mPhitTPsi": phit.T @ m_psi, "mPhitTPsiTilde": phit.T @ m_psi_tilde,
            "mXRefTildePsi": x_tilde.T @ m_psi, "mXRefTildePsiTilde": x_tilde.T @ m_psi_tilde}


def _ffrf_terms_nodal(X, Ms, Psi) -> dict:
    """:func:`ffrf_terms` for M = Ms ⊗ I₃: every term from one Gram matrix of the node-wise mode components.

    With P[i, x, k] = component x of mode k at node i, Q = Ms P and G[x, y, k, l] = Σ_i P[i,x,k] Q[i,y,l],
    and skew(a)ᵀ skew(b) = (a·b) I − b aᵀ, skew(a)ᵀ b = b × a:
    Ψᵀ M Ψ = Σ_x G[x,x], (Ψ̃ᵀ M Ψ̃)[3k+c, 3l+d] = δ_cd Σ_x G[x,x,k,l] − G[d,c,k,l],
    (Ψ̃ᵀ M Ψ)[3k+a, l] = ε_abc G[c,b,k,l]; the Φ_t and x̃ terms likewise with Σ_i and the positions.
    9× fewer sparse and 3× fewer dense operations than the (3n, 3m) skew matrices.
    """
    n, m = len(X), Psi.shape[1]
    eye = np.eye(3)
    P = Psi.reshape(n, 3 * m)                                  # columns (x, k)
    Q = Ms @ P
    G = (P.T @ Q).reshape(3, m, 3, m).transpose(0, 2, 1, 3)    # [x, y, k, l]
    mr = np.einsum("xxkl->kl", G)
    ptpt = eye[None, :, None, :] * mr[:, None, :, None] - G.transpose(2, 1, 3, 0)
    ptp = np.einsum("abc,cbkl->kal", _EPS, G)
    Q3 = Q.reshape(n, 3, m)
    php = Q3.sum(axis=0)                                       # Φ_tᵀ M Ψ (3, m)
    H = (X.T @ Q).reshape(3, 3, m)                             # [c, b, l] = Σ_i x_ic Q[i,b,l]
    xpt = eye[:, None, :] * np.einsum("xxl->l", H)[None, :, None] - H.transpose(1, 2, 0)
    MX = Ms @ X
    C = X.T @ MX                                               # [x, y] = Σ_ij x_ix Ms_ij x_jy
    total_mass = float(Ms.sum())
    return {"mass_reduced": mr, "total_mass": total_mass, "inertia_local": np.trace(C) * eye - C.T,
            "chi_u": MX.sum(axis=0) / total_mass,
            "mPsiTildePsi": ptp.reshape(3 * m, m), "mPsiTildePsiTilde": ptpt.reshape(3 * m, 3 * m),
            "mPhitTPsi": php,
            "mPhitTPsiTilde": _skew_blocks(php.T.reshape(-1, 1)).reshape(m, 3, 3).transpose(1, 0, 2).reshape(3, 3 * m),
            "mXRefTildePsi": np.einsum("abc,cbl->al", _EPS, H), "mXRefTildePsiTilde": xpt.reshape(3, 3 * m)}


# --- the reduction ---------------------------------------------------------------------------------------

#: phases of a reduction, as the progress bar names them
PHASES = ("FE matrices", "factorise K_ii", "fixed-interface modes", "static modes", "reduced matrices")


class _Progress:
    """A tqdm bar over :data:`PHASES` on stderr (shown on a terminal only), with the wall time per phase."""

    def __init__(self, n_dof: int):
        from tqdm.auto import tqdm
        self.bar = tqdm(total=len(PHASES), desc=f"housing reduction ({n_dof:,} DOF)", unit="phase",
                        disable=None, leave=False, bar_format="{desc}: {n}/{total} {bar} [{elapsed}]{postfix}")
        self.phase_s, self._name, self._t0, self._shown = {}, None, 0.0, 0.0

    def start(self, name: str):
        self.stop()
        self._name, self._t0 = name, time.perf_counter()
        self.bar.set_postfix_str(name)

    def note(self, text: str):
        now = time.perf_counter()
        if now - self._shown > 0.5:                   # at most two redraws a second
            self._shown = now
            self.bar.set_postfix_str(f"{self._name}: {text}")

    def stop(self):
        if self._name is not None:
            self.phase_s[self._name] = time.perf_counter() - self._t0
            self.bar.update(1)
            self._name = None

    def close(self):
        self.stop()
        self.bar.close()


def _interface_map(points, names, nodes, centres) -> tuple[np.ndarray, np.ndarray]:
    """Interface DOFs (nodes of ``names`` in order) and the RBE2 map T (nb, 6·(len(names)−1)): u_b = T q.

    q = (u, r) per interface after the first (the base, clamped); node j of an interface with centre c moves
    by u + skew(x_j − c) r, as ``exudyn.FEM`` builds its RBE2 modes.
    """
    dof_b = np.concatenate([(3 * nodes[n][:, None] + np.arange(3)).ravel() for n in names])
    if len(np.unique(dof_b)) != len(dof_b):
        raise ValueError(f"interface node sets {list(names)} overlap: every interface needs its own nodes")
    T = np.zeros((len(dof_b), 6 * (len(names) - 1)))
    row = 3 * len(nodes[names[0]])                 # base rows stay zero: the base is clamped
    for k, name in enumerate(names[1:]):
        p = points[nodes[name]] - centres[name]
        block = np.zeros((len(p), 3, 6))
        block[:, :, :3] = np.eye(3)
        block[:, :, 3:] = _skew_blocks(p.reshape(-1, 1)).reshape(len(p), 3, 3)
        T[row:row + 3 * len(p), 6 * k:6 * k + 6] = block.reshape(-1, 6)
        row += 3 * len(p)
    return dof_b, T


def _craig_bampton(points, K, M, names, nodes, centres, n_modes: int, solver: str, progress: _Progress) -> dict:
    """Hurty–Craig–Bampton modes (RBE2 interfaces, base clamped) and the reduced/FFRF matrices.

    The algorithm of ``exudyn.FEM.FEMinterface.ComputeHurtyCraigBamptonModes`` (RBE2, rigid-body motion of
    the first interface excluded) + ``ObjectFFRFreducedOrderInterface``, with K_ii factorised once — for the
    shift-invert Lanczos of the fixed-interface modes and for the static modes — and no Python loop over nodes.
    """
    import scipy.sparse as sp
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    dof_b, T = _interface_map(points, names, nodes, centres)
    inner = np.ones(K.shape[0], dtype=bool)
    inner[dof_b] = False
    dof_i = np.flatnonzero(inner)
    K_i = K[dof_i]
    Kii, Kib, Mii = K_i[:, dof_i], K_i[:, dof_b], M[dof_i][:, dof_i]
    progress.start("factorise K_ii")
    try:
        factor = SPDFactor(Kii, solver)
    except np.linalg.LinAlgError as e:
        raise ValueError(f"housing stiffness with the interfaces {list(names)} held is not positive definite "
                         f"({e}): is every part of the mesh connected to an interface?") from None
    progress.start("fixed-interface modes")
    factor.on_solve = lambda n: progress.note(f"{n} solves")
    lam, V = eigsh_shift_invert(Kii, Mii, n_modes, factor)
    factor.on_solve = None
    n_solves = factor.n_solves
    progress.start("static modes")
    n_static = T.shape[1]
    Psi = np.zeros((K.shape[0], n_static + n_modes))
    Psi[dof_b, :n_static] = T
    Psi[dof_i, :n_static] = factor.solve(-(Kib @ T))
    factor.free()
    Psi[dof_i, n_static:] = V
    Psi[:, n_static:] = _orient(Psi[:, n_static:])
    progress.start("reduced matrices")
    terms = ffrf_terms(points, M, Psi)
    return {"mode_basis": Psi, "fixed_interface_hz": np.sqrt(np.abs(lam)) / (2 * np.pi),
            "mass_reduced": _round_small(terms.pop("mass_reduced")),
            "stiffness_reduced": _round_small(Psi.T @ (K @ Psi)), "solver": factor.solver,
            "n_solves": n_solves, **terms}


def _craig_bampton_exudyn(mesh: TetMesh, element: str, surface, K, M, names, nodes, weights, n_modes: int,
                          progress: _Progress) -> dict:
    """The same reduction by ``exudyn.FEM`` itself (SuperLU twice, Python loops over nodes): the reference."""
    import exudyn.FEM as exfem   # the only Exudyn use in fem/
    fem = exfem.FEMinterface()
    fem.nodes = {"Position": np.asarray(mesh.points, float)}
    fem.elements = [{"Name": "housing", "Tet4" if element == "tet4" else "Tet10": np.asarray(mesh.tets)}]
    fem.surface = [{"Name": "surface", "Trigs": surface}]
    fem.massMatrix = M.tocsr()
    fem.stiffnessMatrix = K.tocsr()
    fem.nodeSets = [{"Name": n, "NodeNumbers": nodes[n], "NodeWeights": weights[n]} for n in names]
    progress.start("fixed-interface modes")
    fem.ComputeHurtyCraigBamptonModes(boundaryNodesList=[nodes[n].tolist() for n in names],
                                      nEigenModes=n_modes, useSparseSolver=True,
                                      computationMode=exfem.HCBstaticModeSelection.RBE2,
                                      boundaryNodesWeights=[weights[n] for n in names],
                                      excludeRigidBodyMotion=True,
                                      timerTreshold=10 ** 12)   # no timing prints on stdout (--json)
    progress.start("reduced matrices")
    n_static = 6 * (len(names) - 1)
    fem.modeBasis["matrix"][:, n_static:] = _orient(fem.modeBasis["matrix"][:, n_static:])
    cms = exfem.ObjectFFRFreducedOrderInterface(fem)
    return {"mode_basis": np.asarray(fem.modeBasis["matrix"]),
            "fixed_interface_hz": np.asarray(fem.GetEigenFrequenciesHz()),
            "mass_reduced": np.asarray(cms.massMatrixReduced), "stiffness_reduced": np.asarray(cms.stiffnessMatrixReduced),
            "solver": "exudyn", "total_mass": float(cms.totalMass), "inertia_local": np.asarray(cms.inertiaLocal),
            "chi_u": np.asarray(cms.chiU), **{k: np.asarray(getattr(cms, k)) for k in _FFRF_TERMS}}


#: reduction wall time ≈ a · (DOF / 1e5)^p [s] per solver, 30 modes, 2-core machine, idle (through the
#: coarse and full tet10 housings, 33k and 183k DOF: validation/housing.md, "Reduction time")
_TIME_MODEL = {"pardiso": (19.0, 1.2), "cholmod": (22.0, 1.2), "superlu": (50.0, 2.1), "exudyn": (270.0, 1.75)}


def expected_reduction_s(n_dof: int, solver: str = "auto") -> float:
    """Rough wall time [s] of a first reduction of ``n_dof`` FE DOF with ``solver`` on an idle 2-core machine."""
    a, p = _TIME_MODEL[solver if solver == "exudyn" else resolve_solver(solver)]
    return a * (n_dof / 1e5) ** p


def _notice_reduction(n_dof: int, element: str, solver: str, cache_dir):
    """One stderr line before a reduction: size, solver, expected duration (stderr keeps --json output clean)."""
    import sys
    t = expected_reduction_s(n_dof, solver)
    when = f"≈ {t:.0f} s" if t < 90 else f"≈ {t / 60:.0f} min"
    where = f", then cached in {cache_dir}" if cache_dir is not None else ""
    hint = "; `pip install pypardiso` (or cvxopt) makes it several times faster" if (
        solver == "superlu" and t >= 30) else ""
    sys.stderr.write(f"housing: Craig–Bampton reduction of {n_dof // 3:,} nodes ({element}, {n_dof:,} DOF, "
                     f"{solver}) — expect {when} on 2 idle cores, more when busy{where}{hint}\n")


def _save(path: Path, r: ReducedHousing):
    names = list(r.interface_names)
    arrays = {
        "points": r.points, "tets": r.tets, "surface": r.surface,
        "interface_names": np.array(names),
        "interface_nodes": np.concatenate([r.interface_nodes[n] for n in names]),
        "interface_weights": np.concatenate([r.interface_weights[n] for n in names]),
        "interface_offsets": np.cumsum([0] + [len(r.interface_nodes[n]) for n in names]),
        "interface_centres": np.array([r.interface_centres[n] for n in names]),
        "mode_basis": r.mode_basis, "fixed_interface_hz": r.fixed_interface_hz,
        "mass_reduced": r.mass_reduced, "stiffness_reduced": r.stiffness_reduced,
        "f_reduced_hz": r.f_reduced_hz, "total_mass": np.array(r.total_mass),
        "inertia_local": r.inertia_local, "chi_u": r.chi_u,
        **{f"ffrf_{k}": v for k, v in r.ffrf.items()},
    }
    meta = {"mesh_hash": r.mesh_hash, "settings": r.settings, "n_static": r.n_static, "n_modes": r.n_modes,
            "reduction_s": r.reduction_s, "version": CACHE_VERSION}
    save_npz_atomic(path, arrays, meta)


def _load(path: Path) -> ReducedHousing:
    d, meta = load_npz(path)
    names = tuple(str(s) for s in d["interface_names"])
    off = d["interface_offsets"]
    nodes = {n: d["interface_nodes"][off[i]:off[i + 1]] for i, n in enumerate(names)}
    weights = {n: d["interface_weights"][off[i]:off[i + 1]] for i, n in enumerate(names)}
    centres = {n: d["interface_centres"][i] for i, n in enumerate(names)}
    return ReducedHousing(
        points=d["points"], tets=d["tets"], surface=d["surface"], interface_names=names,
        interface_nodes=nodes, interface_weights=weights, interface_centres=centres,
        mode_basis=d["mode_basis"], fixed_interface_hz=d["fixed_interface_hz"],
        mass_reduced=d["mass_reduced"], stiffness_reduced=d["stiffness_reduced"],
        f_reduced_hz=d["f_reduced_hz"], total_mass=float(d["total_mass"]), inertia_local=d["inertia_local"],
        chi_u=d["chi_u"], ffrf={k: d[f"ffrf_{k}"] for k in _FFRF_TERMS}, n_static=int(meta["n_static"]),
        n_modes=int(meta["n_modes"]), mesh_hash=meta["mesh_hash"], settings=meta["settings"],
        reduction_s=float(meta["reduction_s"]), cached=True, cache_file=str(path))


def reduce_housing(mesh: TetMesh, n_modes: int = 30, material: Material = SEED002_STEEL,
                   base_name: str = BASE_NAME, seat_names=SEAT_NAMES, cache_dir=DEFAULT_CACHE_DIR,
                   use_cache: bool = True, matrices=None, element: str = "tet4",
                   solver: str = "auto") -> ReducedHousing:
    """Craig–Bampton reduction of a housing mesh with RBE2 interfaces (base first, then the seats).

    Parameters
    ----------
    mesh : the validated tet mesh (must hold the base and seat node sets)
    n_modes : number of fixed-interface normal modes [-] (≥ 1; the housing uses ≥ 30)
    material : elastic constants [Pa, -] and density [kg/m³]
    base_name, seat_names : node-set names of the interfaces
    cache_dir : folder of the ``.npz`` cache (``None``: no cache)
    use_cache : read an existing cache entry (a new result is written whenever cache_dir is set)
    matrices : optional precomputed (K [N/m], M [kg]) of this mesh
    element : ``"tet4"`` (linear) or ``"tet10"`` (the mesh is made quadratic first: mid-edge nodes added;
        much less stiff in wall bending — see validation/housing.md)
    solver : sparse factorisation of the clamped stiffness — ``"auto"`` (the fastest installed of
        :data:`SOLVERS`), ``"pardiso"``, ``"cholmod"``, ``"superlu"`` — or ``"exudyn"`` (``exudyn.FEM``'s own
        routine: the slow reference). All give the same reduced model to round-off; not part of the cache key.

    Returns
    -------
    ReducedHousing (when computed here, ``extra`` holds ``solver``, ``phase_s`` — wall time per phase [s]
    — and ``n_solves``, the shift-invert solves of the Lanczos iteration)
    """
    n_modes = check_int("n_modes", n_modes, 1, 500)
    element = check_choice("element", element, ("tet4", "tet10"))
    solver = check_choice("solver", solver, REDUCTION_SOLVERS)
    if solver != "exudyn":
        solver = resolve_solver(solver)
    if element == "tet10":
        mesh = to_quadratic_mesh(mesh)
    elif mesh.tets.shape[1] != 4:
        raise ValueError(f"element = 'tet4' is invalid for a mesh with {mesh.tets.shape[1]}-node tets")
    seat_names = tuple(seat_names)
    names = (base_name, *seat_names)
    settings = {"n_modes": n_modes, "interfaces": list(names), "material": asdict(material),
                "static_modes": "RBE2", "element": element}
    mesh_hash = mesh.content_hash()
    path = None
    cache_dir = folder(cache_dir, "housing")
    if cache_dir is not None:
        path = cache_dir / f"cb_{_cache_key(mesh_hash, settings)}.npz"
        if use_cache and path.is_file():
            t0 = time.perf_counter()
            r = load_verified(path, _load, lambda r: r.mesh_hash == mesh_hash and r.settings == settings)
            if r is not None:
                return _replace(r, extra={"load_s": time.perf_counter() - t0})
    for n in names:
        if n not in mesh.node_sets or len(mesh.node_sets[n]) == 0:
            raise ValueError(f"interface {n!r}: node set missing or empty in {mesh.source}")

    nodes = {n: np.asarray(mesh.node_sets[n], dtype=np.int64) for n in names}
    weights = {n: surface_node_weights(mesh, nodes[n]) for n in names}
    centres = {n: weights[n] @ mesh.points[nodes[n]] for n in names}
    surface = mesh.surface_triangles()
    n_dof = 3 * mesh.n_nodes
    _notice_reduction(n_dof, element, solver, cache_dir)
    t0 = time.perf_counter()
    progress = _Progress(n_dof)
    try:
        progress.start("FE matrices")
        if solver == "exudyn":     # the reference as it always ran (threads as they come)
            K, M = matrices if matrices is not None else stiffness_mass(mesh.points, mesh.tets, material)
            red = _craig_bampton_exudyn(mesh, element, surface, K, M, names, nodes, weights, n_modes, progress)
        else:
            with serial_blas():
                K, M = matrices if matrices is not None else stiffness_mass(mesh.points, mesh.tets, material)
                red = _craig_bampton(mesh.points, K, M, names, nodes, centres, n_modes, solver, progress)
    finally:
        progress.close()
    Kr, Mr = red["stiffness_reduced"], red["mass_reduced"]
    r = ReducedHousing(
        points=np.asarray(mesh.points, float), tets=np.asarray(mesh.tets), surface=surface,
        interface_names=names, interface_nodes=nodes, interface_weights=weights, interface_centres=centres,
        mode_basis=red["mode_basis"], fixed_interface_hz=red["fixed_interface_hz"],
        mass_reduced=Mr, stiffness_reduced=Kr, f_reduced_hz=_reduced_eigen_hz(Kr, Mr),
        total_mass=red["total_mass"], inertia_local=red["inertia_local"], chi_u=red["chi_u"],
        ffrf={k: red[k] for k in _FFRF_TERMS}, n_static=6 * (len(names) - 1), n_modes=n_modes,
        mesh_hash=mesh_hash, settings=settings, reduction_s=time.perf_counter() - t0, cached=False,
        cache_file=str(path) if path else "", extra={"solver": red["solver"], "phase_s": progress.phase_s,
                                                         "n_solves": red.get("n_solves")})
    if path is not None:
        _save(path, r)
    return r


def _replace(r: ReducedHousing, **kw) -> ReducedHousing:
    from dataclasses import replace
    return replace(r, **kw)
