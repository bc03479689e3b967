"""The loaded static state of the gearbox over one excitation period, and the system linearised about it.

The linear formulation (:mod:`gearbox_mbs.mbs.linear_model`) in physical coordinates w (full FE system)::

    M ẅ + (D + s G₀) ẇ + K w = Q(t, w, ẇ) + f,      s = Ω / Ω₀

has the sliced mesh laws Q as its only nonlinear, time-varying forces; they act on the coordinates of the
gear-half nodes ("mesh coordinates" m). Ω is the drive speed, Ω₀ the one the model was assembled at.

**Excitation period.** Everything the meshes see repeats after a drive-shaft angle Θ: the mesh period for
perfect gears and mesh-periodic deviations (profile, lead, crowning, fixed tilt, STE harmonics), else the
least common period of the meshes and of the shafts whose angles the deviations follow (eccentricity,
rotating tilt) — found by evaluating the laws' gap functions (:func:`excitation_period`).

**Loaded static path.** At N drive angles θ of one period, w_s(θ) solves K w = f + Q_k(θ, w) (Q_k: the
mesh laws without their damping; unilateral contact and friction included) by Newton's method with the
laws' exact Jacobian, *with the speed drive held at its mean lag* ε̄ (the drive's spin coordinate fixed; ε̄
such that the hold adds no mean torque). The drive is a soft PD spring (its rigid-train mode near 15 Hz lies
far below the mesh frequencies): a plain static solution would let the whole train swing on it with every
fluctuation of the friction torque and shift the mesh phase by it (and Newton cycles there, the phase entering
the slice stiffness); in operation that swing is held by the train's inertia. Any path is admissible for the
harmonic solution (:mod:`gearbox_mbs.frequency.harmonic`), the held one keeps the dynamic part small. The
unknowns are condensed onto the mesh coordinates: with a reference mesh stiffness K_r (the laws' Jacobian in
full contact at θ = 0) and A = K + K_r (drive row and column replaced by the hold),

    w = w_f + H g,   w_f = A⁻¹ f,   H = A⁻¹ P_m,   g = Q_k(θ, w_m) + K_r w_m,

exact, so that a Newton step is a dense solve of the size of the mesh coordinates.

**Mean loaded mesh stiffness** (the one the modes use): the laws' Jacobians with the actual contact pattern at
the static states, *averaged over the grid of one excitation period* (not taken at the mean phase),
K̄_m = ⟨−∂Q/∂w⟩, C̄_m = ⟨−∂Q/∂ẇ⟩. The damping of the laws enters at ẇ = 0 through the gap rates at the
nominal speed (zero for perfect gears): the forces and Jacobians are affine in the speed, Q = Q_k + s ΔQ,
K̄_m(Ω) = K̄_k + s ΔK̄ with the increments taken at Ω₀ (:meth:`LoadedState.matrices`).

**Meshes of law 'linear'** (:class:`~gearbox_mbs.contact.mesh_force.LinearSpurMesh`, bilateral springs: the ROSS
reference rotor) have no contact state: with no torque the static state is w = 0 (no mesh load), their mean
stiffness k̄ b bᵀ and damping c̄ b bᵀ are already in the model's K and D, and K̄_m, C̄_m hold only the grid means
of the variation (k(θ) − k̄) b bᵀ, (c(θ) − c̄) b bᵀ (zero for a constant stiffness) (:func:`unloaded_state`).
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from gearbox_mbs.contact.mesh_force import LinearSpurMesh, SlicedHalfMesh
from gearbox_mbs.errors import check_int, ParameterError
from gearbox_mbs.fem.shaft_fe import NODE_DOF
from gearbox_mbs.mbs.builder import shaft_ratios
from gearbox_mbs.mbs.linear_model import assemble_linear_model

#: largest number of static solves over one excitation period [-]
MAX_GRID = 1 << 17
#: longest grid whose Jacobians are kept point by point (the parametric harmonic solution needs them) [-]
MAX_PERIODIC_GRID = 4096
#: default grid points per cycle of the fastest mesh [-]: the friction force turns over within ≈ 0.1 % of a
#: cycle at every pitch-point passage, so the path has steps whose sampled Fourier coefficients converge only
#: as 1/N (validation/frequency_domain.md)
POINTS_PER_CYCLE = 1024
#: default grid points per mesh cycle when the excitation period spans many mesh cycles (shaft-order deviations)
LONG_PERIOD_PER_CYCLE = 64
#: grid points per mesh cycle of the iteration on the mean drive lag [-]
COARSE_PER_CYCLE = 64


def exact_ratios(train) -> dict:
    """Signed speed ratio of every shaft to the drive shaft as exact fractions (from the tooth counts)."""
    return shaft_ratios(train, exact=True)


def _lcm(a: Fraction, b: Fraction) -> Fraction:
    """Least common multiple of two positive fractions."""
    return Fraction(math.lcm(a.numerator, b.numerator), math.gcd(a.denominator, b.denominator))


def mesh_periods(train) -> dict:
    """Mesh period of every mesh in drive-shaft revolutions, 1 / (|r_pinion| z_pinion) [rev]."""
    r = exact_ratios(train)
    return {m.name: 1 / (abs(r[train.gear(m.pinion).shaft]) * train.gear(m.pinion).gear.teeth) for m in train.meshes}


def shaft_periods(train) -> dict:
    """One revolution of every shaft in drive-shaft revolutions, 1 / |r_shaft| [rev]."""
    return {s: 1 / abs(v) for s, v in exact_ratios(train).items()}


def _gaps_repeat(model, period_rev: Fraction, n_samples: int = 12) -> bool:
    """True if every half-mesh gap function takes the same values one candidate period later."""
    om = model.scenario.omega
    dt = float(period_rev) * 2 * math.pi / om
    span = 3.7 * float(min(mesh_periods(model.train).values())) * 2 * math.pi / om     # a few mesh cycles
    for hm in model.half_meshes:
        law = hm.law
        if getattr(law, "gap", None) is None:      # linear meshes: no gap (their stiffness repeats per mesh cycle)
            continue
        for i in range(n_samples):
            t = (i + 0.37) / n_samples * span
            a = law.gap(*law.nominal(t)[:2])
            b = law.gap(*law.nominal(t + dt)[:2])
            for x, y in zip(a, b):
                x, y = np.asarray(x, float), np.asarray(y, float)
                if not np.allclose(x, y, rtol=1e-7, atol=1e-13 + 1e-7 * float(np.max(np.abs(x), initial=0.0))):
                    return False
    return True


def excitation_period(model) -> Fraction:
    """Drive-shaft revolutions after which every mesh law repeats (see the module docstring) [rev]."""
    meshes = list(mesh_periods(model.train).values())
    base = meshes[0]
    for p in meshes[1:]:
        base = _lcm(base, p)
    shafts = shaft_periods(model.train)
    candidates = {base}
    for k in range(1, len(shafts) + 1):
        for sub in itertools.combinations(shafts.values(), k):
            p = base
            for q in sub:
                p = _lcm(p, q)
            candidates.add(p)
    for p in sorted(candidates):
        if _gaps_repeat(model, p):
            return p
    raise ValueError("the mesh deviations repeat over no common period of the meshes and shafts "
                     "(is a deviation not periodic in the shaft angles?)")


@dataclass
class HalfMeshState:
    """One half-mesh along the static path.

    Attributes
    ----------
    pair, half : names; loc : (12,) positions of its two gear nodes in the mesh coordinates
    normal : (3,) normal of the loaded flank (drive flank, back flank in coast) [-]
    dte_row : (12,) DTE = dte_row · w (mean normal approach / cos β_b, the results-file channel) [-]
    force_k : (N,) static mesh force Σ F_j [N]; force_d : (N,) its damping increment at Ω₀ [N]
    grad_k, grad_d : (N, 12) ∂F/∂w of the undamped law and its damping increment at Ω₀ [N/m, N/rad]
    grad_t : (N, 12) ∂F/∂ẇ [N·s/m]
    k_mean, k_mean_d, c_mean : (12, 12) this half's share of K̄_k, ΔK̄ (at Ω₀) and C̄_m (a law 'linear': beyond
        its constant part k̄ b bᵀ, c̄ b bᵀ, which the model's K and D hold)
    slice_force : (N, S) static slice forces [N]; slice_stiffness : (N, S) [N/m]
    B : (S, 12) slice rows δ_j = B_j·w − g_j [-]; damping_coef : c_j / k_j [s]
    """

    pair: str
    half: str
    loc: np.ndarray
    normal: np.ndarray
    dte_row: np.ndarray
    force_k: np.ndarray
    force_d: np.ndarray
    grad_k: np.ndarray
    grad_d: np.ndarray
    grad_t: np.ndarray
    k_mean: np.ndarray
    k_mean_d: np.ndarray
    c_mean: np.ndarray
    slice_force: np.ndarray
    slice_stiffness: np.ndarray
    B: np.ndarray
    damping_coef: float

    @property
    def name(self) -> str:
        return f"{self.pair}.{self.half}"


@dataclass
class LoadedState:
    """The loaded static state over one excitation period and the mean mesh matrices (module docstring).

    Attributes
    ----------
    model : the :class:`~gearbox_mbs.mbs.linear_model.LinearModel` (full FE system, assembled at Ω₀)
    omega0 : Ω₀ [rad/s]; period_rev : excitation period Θ in drive revolutions (exact) [rev]
    theta : (N,) drive angles of the grid [rad]; mesh_coords : (n_m,) physical indices of the mesh coordinates
    w_f : (n,) [m, rad]; H : (n, n_m) — w_s(θ) = w_f + H g(θ); g : (N, n_m) [N, N·m]
    w_m : (N, n_m) static mesh coordinates [m, rad]
    q_k : (N, n_m) static mesh forces Q_k [N, N·m]; q_d : (N, n_m) their damping increment at Ω₀
    k_mesh, k_mesh_d, c_mesh : (n_m, n_m) K̄_k, ΔK̄ (at Ω₀) [N/m …], C̄_m [N·s/m …]
    halves : list of :class:`HalfMeshState`; newton_iterations : total Newton iterations [-]
    jacobians : (3, N, n_m, n_m) the mesh Jacobians at every grid point — ∂(−Q)/∂w undamped, its damping
        increment at Ω₀, ∂(−Q)/∂ẇ — whose means are ``k_mesh``, ``k_mesh_d``, ``c_mesh`` (None for grids longer
        than :data:`MAX_PERIODIC_GRID`)
    """

    model: object
    omega0: float
    period_rev: Fraction
    theta: np.ndarray
    mesh_coords: np.ndarray
    w_f: np.ndarray
    H: np.ndarray
    g: np.ndarray
    w_m: np.ndarray
    q_k: np.ndarray
    q_d: np.ndarray
    k_mesh: np.ndarray
    k_mesh_d: np.ndarray
    c_mesh: np.ndarray
    halves: list
    newton_iterations: int
    jacobians: np.ndarray | None = None

    @property
    def n_grid(self) -> int:
        return len(self.theta)

    @property
    def n(self) -> int:
        return self.model.n

    def static(self, i=None) -> np.ndarray:
        """Static state w_s at grid point ``i`` (None: the period mean) [m, rad] (n,)."""
        g = self.g.mean(axis=0) if i is None else self.g[i]
        return self.w_f + self.H @ g

    def scatter(self, A) -> sps.csr_matrix:
        """An (n_m, n_m) mesh-coordinate matrix as a sparse (n, n) physical one."""
        r, c = np.meshgrid(self.mesh_coords, self.mesh_coords, indexing="ij")
        return sps.csr_matrix((np.asarray(A).ravel(), (r.ravel(), c.ravel())), shape=(self.n, self.n))

    def mesh_stiffness(self, omega: float) -> np.ndarray:
        """K̄_m(Ω) = K̄_k + (Ω/Ω₀) ΔK̄ on the mesh coordinates [N/m …]; ``omega`` [rad/s]."""
        return self.k_mesh + (omega / self.omega0) * self.k_mesh_d

    def matrices(self, omega: float) -> tuple:
        """(M, C, K) sparse physical matrices linearised about the loaded state at drive speed ``omega``
        [rad/s]: C = D + (Ω/Ω₀) G₀ + C̄_m, K = K + K̄_m(Ω)."""
        m = self.model
        D = m.C - m.G
        C = (D + (omega / self.omega0) * m.G + self.scatter(self.c_mesh)).tocsr()
        K = (m.K + self.scatter(self.mesh_stiffness(omega))).tocsr()
        return m.M.tocsr(), C, K

    def harmonic_index(self, order: Fraction) -> int | None:
        """Harmonic of the period at a drive order ``order`` (None if the order is not one of its lines)."""
        k = Fraction(order) * self.period_rev
        return int(k) if k.denominator == 1 and 0 < k < self.n_grid // 2 else None


def _law_copy(law, **changes):
    """A shallow copy of a mesh law with attributes changed (none of them enters its precomputed tables)."""
    new = copy.copy(law)
    for k, v in changes.items():
        setattr(new, k, v)
    return new


def _flank_normal(model, law):
    return law.geometry.normal if model.scenario.torque >= 0 else law.geometry.normal_back


def linear_model(train, scenario, housing=None, compiled: bool | None = None):
    """The linear formulation of ``train`` at ``scenario``'s final speed as a full FE system (no condensation),
    the speed ramp removed (a constant speed)."""

    sc = scenario.with_(speed_ramp_s=0.0) if scenario.speed_ramp_s else scenario
    return assemble_linear_model(train, sc, housing=housing, cutoff_hz=None,
                                 compiled=sc.solver.compiled if compiled is None else compiled)


def loaded_state(model, points_per_cycle: int | None = None, max_iter: int = 60) -> LoadedState:
    """Solve the loaded static state over one excitation period and average the mesh Jacobians.

    Parameters
    ----------
    model : :class:`~gearbox_mbs.mbs.linear_model.LinearModel` assembled with ``cutoff_hz=None`` at a constant
        speed (:func:`linear_model`)
    points_per_cycle : static solves per cycle of the fastest mesh [-] (≥ 8; default :data:`POINTS_PER_CYCLE`, or
        :data:`LONG_PERIOD_PER_CYCLE` when the excitation period spans more than 4 mesh cycles)
    max_iter : Newton iterations per point [-]
    """
    if model.reduction is not None:
        raise ParameterError("model.reduction", "Craig–Bampton", "must be None: assemble with cutoff_hz=None")
    if model.scenario.speed_ramp_s:
        raise ParameterError("scenario.speed_ramp_s", model.scenario.speed_ramp_s, "must be 0 (a constant speed)")
    laws = [type(hm.law) for hm in model.half_meshes]
    if not laws:
        raise ParameterError("train.meshes", "()", "must hold at least one mesh (the static path follows its cycle)")
    if all(t is LinearSpurMesh for t in laws):
        return unloaded_state(model, points_per_cycle)
    for hm in model.half_meshes:
        if not isinstance(hm.law, SlicedHalfMesh):
            raise ParameterError(f"mesh {hm.pair!r} law", type(hm.law).__name__,
                                 "must be the sliced mesh law ('sliced') for the loaded static state, or every "
                                 "mesh of the train of law 'linear' (unloaded state)")
    sc = model.scenario
    om0 = sc.omega
    period = excitation_period(model)
    cycles = max(float(period / p) for p in mesh_periods(model.train).values())
    if points_per_cycle is None:
        points_per_cycle = POINTS_PER_CYCLE if cycles <= 4 else LONG_PERIOD_PER_CYCLE
    ppc = check_int("points_per_cycle", points_per_cycle, 8, 8192)

    N = int(round(ppc * cycles))
    if N > MAX_GRID:
        raise ParameterError("points_per_cycle", ppc, f"gives {N} static solves over the excitation period of "
                             f"{float(period):g} drive revolutions (at most {MAX_GRID}): lower it")
    theta = 2 * math.pi * float(period) * np.arange(N) / N
    times = theta / om0
    # mesh coordinates and the laws: static (undamped, exact contact), damped (exact contact), reference
    halves = []
    for hm in model.half_meshes:
        idx = np.concatenate([model.block(hm.node1), model.block(hm.node2)])
        halves.append((hm, idx))
    mcoords = np.unique(np.concatenate([idx for _, idx in halves]))
    nm = len(mcoords)
    locs = [np.searchsorted(mcoords, idx) for _, idx in halves]
    laws_k = [_law_copy(hm.law, damping_ratio_coef=0.0, jacobian_assumes_contact=False) for hm, _ in halves]
    laws_d = [_law_copy(hm.law, jacobian_assumes_contact=False) for hm, _ in halves]
    laws_r = [_law_copy(hm.law, damping_ratio_coef=0.0, jacobian_assumes_contact=True) for hm, _ in halves]

    def forces(laws, t, wm, wtm):
        Q = np.zeros(nm)
        for law, loc in zip(laws, locs):
            Q[loc] += law.force_small(t, wm[loc], wtm[loc])
        return Q

    def jac(laws, t, wm, wtm, f_q, f_qt):
        J = np.zeros((nm, nm))
        for law, loc in zip(laws, locs):
            J[np.ix_(loc, loc)] += law.jacobian_small(t, wm[loc], wtm[loc], f_q, f_qt)
        return J

    zero = np.zeros(nm)
    Kr = jac(laws_r, times[0], zero, zero, 1.0, 0.0)
    n = model.n
    f = np.zeros(n)
    for key, sign in zip(model.load_nodes, model.load_signs):
        f[model.offsets[key] + NODE_DOF - 1] += sign * sc.torque
    d = model.offsets[model.drive_node] + NODE_DOF - 1            # spin coordinate of the drive node
    if not model.gains["k_p"] > 0:
        raise ParameterError("drive k_p", model.gains["k_p"], "must be > 0 N·m/rad (a speed drive holds the train)")
    if d in set(mcoords.tolist()):
        raise ParameterError("drive_z", model.layout.drive_z, "must not be at a gear half (the drive node is held)")
    r, c = np.meshgrid(mcoords, mcoords, indexing="ij")
    A = (model.K + sps.csr_matrix((Kr.ravel(), (r.ravel(), c.ravel())), shape=(n, n))).tocsc()
    # the drive coordinate held at ε̄ (row and column d replaced by the identity): w = w_a + ε̄ w_b + H g
    keep = np.ones(n)
    keep[d] = 0.0
    Dk = sps.diags(keep)
    Ah = (Dk @ A @ Dk + sps.csr_matrix(([1.0], ([d], [d])), shape=(n, n))).tocsc()
    rhs = np.zeros((n, nm + 2))
    rhs[:, 0] = f * keep
    rhs[:, 1] = -A[:, [d]].toarray().ravel() * keep
    rhs[d, 1] = 1.0
    rhs[mcoords, 2 + np.arange(nm)] = 1.0
    X = spla.splu(Ah).solve(rhs)
    w_a, w_b, H = X[:, 0], X[:, 1], X[:, 2:]
    Hmm = H[mcoords]
    Kd = model.K[[d]].toarray().ravel()                          # reaction λ = K[d]·w − f[d] on the held coordinate
    eps = float(spla.splu(A).solve(f)[d])                         # start: the linear solution in full contact
    eye = np.eye(nm)
    iters = 0

    def path(idx, w_f, wm):
        """Static mesh coordinates, forces Q_k and g at the grid points ``idx`` (continuation from ``wm``)."""
        nonlocal iters
        wf_m = w_f[mcoords]
        W, Qs = np.zeros((len(idx), nm)), np.zeros((len(idx), nm))
        for r_, i in enumerate(idx):
            t = times[i]
            for _ in range(max_iter):
                Q = forces(laws_k, t, wm, zero)
                R = wm - wf_m - Hmm @ (Q + Kr @ wm)
                J = jac(laws_k, t, wm, zero, 1.0, 0.0)
                dw = np.linalg.solve(eye - Hmm @ (Kr - J), -R)
                wm = wm + dw
                iters += 1
                if np.max(np.abs(dw)) <= 1e-11 * max(np.max(np.abs(wm)), 1e-9):
                    break
            else:
                raise RuntimeError(f"loaded static state: Newton did not converge at drive angle {theta[i]:.6g} "
                                   f"rad in {max_iter} iterations")
            W[r_], Qs[r_] = wm, forces(laws_k, t, wm, zero)
        return W, Qs

    # the mean drive lag ε̄ (the hold adds no mean torque) on a coarse grid, then the full grid once
    coarse = np.arange(0, N, max(1, N // int(round(min(COARSE_PER_CYCLE, ppc / 8) * cycles))))
    wm = (w_a + eps * w_b)[mcoords]
    for _ in range(8):
        w_f = w_a + eps * w_b
        Wc, Qc = path(coarse, w_f, wm)
        wm = Wc[0]
        reaction = Kd @ w_f + (Kd @ H) @ (Qc + Wc @ Kr.T).mean(axis=0) - f[d]   # mean torque of the hold [N·m]
        step = -reaction / model.gains["k_p"]                   # a rigid turn of the train costs k_p only
        eps += step
        if abs(step) <= 1e-10 * max(abs(eps), 1e-6):
            break
    w_f = w_a + eps * w_b
    W, Qk = path(np.arange(N), w_f, wm)
    G = Qk + W @ Kr.T
    Qd = np.zeros((N, nm))
    # per grid point and half: ∂(−Q)/∂w of the undamped law, the increment of the damped one (gap rates at the
    # nominal speed, ẇ = 0), ∂(−Q)/∂ẇ (the mesh damping matrix); the half's forces Q_k and damping increment
    keep_grid = N <= MAX_PERIODIC_GRID
    jac_grid = np.zeros((3, N if keep_grid else 1, nm, nm))
    per_sum = np.zeros((len(halves), 3, 12, 12))
    rows = np.zeros((len(halves), 3, N, 12))              # ∂F/∂w (undamped, damped increment), ∂F/∂ẇ
    half_q = np.zeros((len(halves), 2, N, 12))
    normals = [np.asarray(_flank_normal(model, hm.law), float) for hm, _ in halves]
    for i, t in enumerate(times):
        for h, (lk, ld, loc) in enumerate(zip(laws_k, laws_d, locs)):
            w = W[i, loc]
            qk = lk.force_small(t, w, zero[loc])
            qd = ld.force_small(t, w, zero[loc]) - qk
            jk = lk.jacobian_small(t, w, zero[loc], 1.0, 0.0)
            parts = (jk, ld.jacobian_small(t, w, zero[loc], 1.0, 0.0) - jk, ld.jacobian_small(t, w, zero[loc], 0.0, 1.0))
            half_q[h, 0, i], half_q[h, 1, i] = qk, qd
            Qd[i, loc] += qd
            for part, J in enumerate(parts):
                per_sum[h, part] += J
                rows[h, part, i] = -normals[h] @ J[6:9]
                if keep_grid:
                    jac_grid[part, i][np.ix_(loc, loc)] += J
    if not keep_grid:
        for h, loc in enumerate(locs):
            for part in range(3):
                jac_grid[part, 0][np.ix_(loc, loc)] += per_sum[h, part] / N
    states = []
    for h, ((hm, _), lk, loc) in enumerate(zip(halves, laws_k, locs)):
        slices = lk.channels_small(times, W[:, loc], np.zeros((N, 12)))["slice_force"]
        kk = np.array([lk.stiffness(lk.nominal(t)[0] + W[i, loc[5]])[0] for i, t in enumerate(times)])
        n_drive = hm.law.geometry.normal
        jk, jd, jt = per_sum[h] / N
        states.append(HalfMeshState(
            pair=hm.pair, half=hm.half, loc=loc, normal=normals[h],
            dte_row=hm.law.B.mean(axis=0) / math.hypot(n_drive[0], n_drive[1]),
            force_k=half_q[h, 0][:, 6:9] @ normals[h], force_d=half_q[h, 1][:, 6:9] @ normals[h],
            grad_k=rows[h, 0], grad_d=rows[h, 1], grad_t=rows[h, 2], k_mean=jk, k_mean_d=jd, c_mean=jt,
            slice_force=slices, slice_stiffness=kk, B=np.array(hm.law.B),
            damping_coef=float(hm.law.damping_ratio_coef)))
    jac_mean = jac_grid.mean(axis=1)
    return LoadedState(model=model, omega0=om0, period_rev=period, theta=theta, mesh_coords=mcoords, w_f=w_f, H=H,
                       g=G, w_m=W, q_k=Qk, q_d=Qd, k_mesh=jac_mean[0], k_mesh_d=jac_mean[1], c_mesh=jac_mean[2],
                       halves=states, newton_iterations=iters, jacobians=jac_grid if keep_grid else None)


def unloaded_state(model, points_per_cycle: int | None = None) -> LoadedState:
    """The static state of a train whose meshes are all of law 'linear' (bilateral springs), with no torque:
    w = 0 at every drive angle (no mesh load), and the grid means of the meshes' stiffness and damping beyond
    the constant parts k̄ b bᵀ, c̄ b bᵀ the model's K and D hold (module docstring).

    Parameters
    ----------
    model : :class:`~gearbox_mbs.mbs.linear_model.LinearModel` (``cutoff_hz=None``, constant speed) whose meshes
        are all :class:`~gearbox_mbs.contact.mesh_force.LinearSpurMesh`; any drive gain (0: free spin, as ROSS)
    points_per_cycle : grid points per mesh cycle [-] (≥ 8; default :data:`POINTS_PER_CYCLE`)
    """
    sc = model.scenario
    if sc.torque != 0.0:
        raise ParameterError("scenario.torque", sc.torque, "must be 0 N·m for meshes of law 'linear' (the frequency "
                             "domain takes them unloaded; use the law 'sliced' for a loaded mesh)")
    om0 = sc.omega
    if not om0 > 0:
        raise ParameterError("scenario.speed_rpm", sc.speed_rpm, "must be > 0 1/min (the grid follows the mesh cycle)")
    period = excitation_period(model)
    cycles = max(float(period / p) for p in mesh_periods(model.train).values())
    ppc = check_int("points_per_cycle", POINTS_PER_CYCLE if points_per_cycle is None else points_per_cycle, 8, 8192)
    N = int(round(ppc * cycles))
    theta = 2 * math.pi * float(period) * np.arange(N) / N
    times = theta / om0
    idx = [np.concatenate([model.block(hm.node1), model.block(hm.node2)]) for hm in model.half_meshes]
    mcoords = np.unique(np.concatenate(idx))
    nm = len(mcoords)
    locs = [np.searchsorted(mcoords, i) for i in idx]
    keep_grid = N <= MAX_PERIODIC_GRID
    jac_grid = np.zeros((3, N if keep_grid else 1, nm, nm))
    zero = np.zeros(12)
    states = []
    for hm, loc in zip(model.half_meshes, locs):
        law = hm.law
        jk = np.array([law.jacobian_small(t, zero, zero, 1.0, 0.0) for t in times])      # (N, 12, 12)
        jt = np.array([law.jacobian_small(t, zero, zero, 0.0, 1.0) for t in times])
        normal = np.asarray(law.geometry.normal, float)
        k_bar, c_bar = law.matrix_part()
        if keep_grid:
            jac_grid[0][:, loc[:, None], loc[None, :]] += jk
            jac_grid[2][:, loc[:, None], loc[None, :]] += jt
        else:
            jac_grid[0, 0][np.ix_(loc, loc)] += jk.mean(axis=0)
            jac_grid[2, 0][np.ix_(loc, loc)] += jt.mean(axis=0)
        k_t = np.array([law.stiffness_damping(t)[0] for t in times])
        states.append(HalfMeshState(
            pair=hm.pair, half=hm.half, loc=loc, normal=normal, dte_row=np.array(law.b),
            force_k=np.zeros(N), force_d=np.zeros(N), grad_k=-jk[:, 6:9, :].transpose(0, 2, 1) @ normal,
            grad_d=np.zeros((N, 12)), grad_t=-jt[:, 6:9, :].transpose(0, 2, 1) @ normal,
            k_mean=jk.mean(axis=0), k_mean_d=np.zeros((12, 12)), c_mean=jt.mean(axis=0),
            slice_force=np.zeros((N, 1)), slice_stiffness=k_t[:, None], B=np.array(law.b)[None, :],
            damping_coef=c_bar / k_bar if k_bar > 0 else 0.0))
    jac_mean = jac_grid.mean(axis=1)
    return LoadedState(model=model, omega0=om0, period_rev=period, theta=theta, mesh_coords=mcoords,
                       w_f=np.zeros(model.n), H=np.zeros((model.n, nm)), g=np.zeros((N, nm)), w_m=np.zeros((N, nm)),
                       q_k=np.zeros((N, nm)), q_d=np.zeros((N, nm)), k_mesh=jac_mean[0], k_mesh_d=jac_mean[1],
                       c_mesh=jac_mean[2], halves=states, newton_iterations=0,
                       jacobians=jac_grid if keep_grid else None)


def linearise(train, scenario, housing=None, points_per_cycle: int | None = None) -> LoadedState:
    """:func:`loaded_state` of ``train`` operated as ``scenario`` (its final speed, constant; its torque)."""
    return loaded_state(linear_model(train, scenario, housing=housing), points_per_cycle)
