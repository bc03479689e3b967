"""Steady-state response to the mesh excitation against speed, linearised about the loaded static state.

Linearisation. With w_s(θ) the loaded static path of :mod:`gearbox_mbs.frequency.linearisation` (θ = Ω t;
any path is admissible, the held one keeps w − w_s small) the mesh forces are expanded about it,
Q(t, w, ẇ) ≈ Q₀(t) − J(t)(w − w_s) − C(t) ẇ, Q₀ = Q(t, w_s, 0), J, C the laws' Jacobians on the path (exact
while no slice changes contact: the laws are piecewise linear in w and ẇ, smooth in the mesh phase). This
gives a linear system with periodic coefficients::

    M ẅ + (D + (Ω/Ω₀) G₀ + C(t)) ẇ + (K + J(t)) w = f + Q₀(t) + J(t) w_s(t)

whose right-hand side holds the loaded static transmission error of the deviations and the stiffness
fluctuation (through the path, J w_s and the forces on it), the friction along it and the damping of the gap
rates. It is solved at the harmonics ν_h = h Ω / Θ of the excitation period Θ [rev] by one of two methods:

* ``periodic`` (default; Hill's method): the harmonics h = −K … K are solved together, coupled by the
  fluctuation of J and C about their means (:func:`coupled_harmonics`), condensed onto the mesh coordinates
  through the dynamic compliances of the time-invariant part (one sparse complex factorisation per harmonic
  and speed); K = the highest line + 2 by default. Exact within the linearisation, up to the truncation at K.
* ``first-order``: each line alone about the mean Jacobians, M ẅ + (…+ C̄) ẇ + (K + J̄) w = f + Q₀ + J̄ w_s —
  the product of the fluctuation of the mesh stiffness and damping with the dynamic part w − w_s (and with
  the path's velocity) is **neglected**: second order in the fluctuation; quasi-statically exact (the path).
  Validation: 1×GMF within ≈ 1–2 % of the periodic solution, higher lines up to 20–30 % off
  (validation/frequency_domain.md).

Neither follows a change of the contact pattern by the dynamic part — where the dynamic slice forces would pull
a statically loaded slice out of contact the linearisation ends; each speed says so (``contact_lost``).

Channels (names of the results-file contract, docs/architecture.md), complex peak amplitudes X with
x(t) = Σ Re(X e^{iν t}): ``mesh_force.<pair>.<half>`` (linearised about the static path, as the mesh forces),
``dte.<pair>.<half>``, ``bearing_force.<bearing>.<x|y|z>``, ``housing_acc.<seat>.<x|y|z>`` (the seat sensors
of the time-domain model), ``torque.<drive shaft>`` and, with a housing, ``erp.housing`` (equivalent radiated
power [W], :mod:`gearbox_mbs.frequency.radiation`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from gearbox_mbs.blas import serial_blas
from gearbox_mbs.errors import check_choice, check_int, check_real, ParameterError
from gearbox_mbs.fem.shaft_fe import PHI
from gearbox_mbs.frequency.linearisation import exact_ratios, mesh_periods
from gearbox_mbs.frequency.radiation import SurfaceRadiation
from gearbox_mbs.mbs.housing import interface_sign, sensor_node
from gearbox_mbs.post.run_info import shaft_order

AXES = ("x", "y", "z")
#: harmonic solution methods (see :func:`harmonic_sweep`)
METHODS = ("periodic", "first-order")
#: most harmonics of the excitation period coupled by the periodic method (one factorisation each per speed)
MAX_COUPLED = 32


@dataclass(frozen=True)
class Line:
    """One excitation line: ``label`` (as :func:`gearbox_mbs.post.signal.gear_lines`), harmonic ``k`` of the excitation
    period, ``order`` per drive-shaft revolution [-]."""

    label: str
    k: int
    order: float


def shaft_labels(model) -> dict:
    """Shaft name → ``f1`` (drive shaft), ``f2``, … in the order of the model's speed ratios (as the results
    files, :func:`gearbox_mbs.post.run_info.operating_point`)."""
    return {n: f"f{i + 1}" for i, n in enumerate(shaft_order(model.ratios))}


def excitation_lines(state, n_harmonics: int = 4, n_sidebands: int = 3, n_shaft_orders: int = 6) -> list:
    """GMF harmonics 1 … ``n_harmonics`` of the first mesh and, when the excitation period is longer than the
    mesh period (deviations that follow the shaft angles), their sidebands ±1 … ``n_sidebands`` and the shaft
    orders 1 … ``n_shaft_orders`` of every shaft — those that are harmonics of the period."""

    train = state.model.train
    mesh = train.meshes[0]
    gmf = 1 / mesh_periods(train)[mesh.name]                    # GMF order per drive revolution
    ratios = exact_ratios(train)
    labels = shaft_labels(state.model)
    out = []

    def add(label, order):
        k = state.harmonic_index(order)
        if k is not None and k not in {ln.k for ln in out}:
            out.append(Line(label, k, float(order)))

    for h in range(1, n_harmonics + 1):
        add(f"{h}xGMF", h * gmf)
    if state.period_rev != mesh_periods(train)[mesh.name]:
        for h in range(1, n_harmonics + 1):
            for sh, r in ratios.items():
                for m in range(1, n_sidebands + 1):
                    for s, sign in ((1, "+"), (-1, "-")):
                        add(f"{h}xGMF{sign}{m}x{labels[sh]}", h * gmf + s * m * abs(r))
        for sh, r in ratios.items():
            for m in range(1, n_shaft_orders + 1):
                add(f"{m}x{labels[sh]}", m * abs(r))
    return out


@dataclass
class HarmonicSweep:
    """Line amplitudes of every channel against speed.

    Attributes
    ----------
    speed_rpm : (n_s,) drive speeds [1/min]; lines : list of :class:`Line`
    channels : name → (n_s, n_lines) complex peak amplitudes [channel unit]
    contact_lost : (n_s,) a statically loaded slice would leave contact (the linearisation ends there)
    min_slice_force_ratio : (n_s,) least dynamic slice force over its mean static value, all halves [-]
    stats : wall time [s], method, coupled harmonics K, coordinates, grid points, period, notes
    erp_regions : region → share of the ERP summed over speeds and lines (with a housing) [-]
    erp_peak : (speed index, line index, per-triangle ERP [W]) of the loudest point, or None
    solution : per speed (harmonics, complex peak coordinates) when asked (``keep_solution``)
    """

    speed_rpm: np.ndarray
    lines: list
    channels: dict
    contact_lost: np.ndarray
    min_slice_force_ratio: np.ndarray
    stats: dict = field(default_factory=dict)
    erp_regions: dict = field(default_factory=dict)
    erp_peak: tuple | None = None
    solution: list = field(default_factory=list)

    def frequency_hz(self) -> np.ndarray:
        """(n_s, n_lines) line frequencies [Hz]."""
        return self.speed_rpm[:, None] / 60.0 * np.array([ln.order for ln in self.lines])[None, :]

    def amplitude(self, channel: str, label: str) -> np.ndarray:
        """(n_s,) peak amplitude of ``channel`` at line ``label`` [channel unit]."""
        j = [ln.label for ln in self.lines].index(label)
        return np.abs(self.channels[channel][:, j])

    def as_dict(self) -> dict:
        """The JSON contract of ``gearbox-mbs harmonic`` (amplitudes; ERP is a power, not an amplitude)."""
        ch = {name: {ln.label: np.abs(X[:, j]).tolist() for j, ln in enumerate(self.lines)}
              for name, X in self.channels.items()}
        return dict(speed_rpm=self.speed_rpm.tolist(), channels=ch,
                    lines=[dict(label=ln.label, order=ln.order) for ln in self.lines],
                    contact_lost=self.contact_lost.tolist(), min_slice_force_ratio=self.min_slice_force_ratio.tolist(),
                    erp_regions=self.erp_regions, stats=self.stats)


class _Pattern:
    """Sparse matrices on one common pattern, combined through their data arrays (no re-assembly per solve)."""

    def __init__(self, mats):
        total = sum(abs(sps.csc_matrix(A)) for A in mats).tocsc()
        total.sum_duplicates()
        total.sort_indices()
        self.shape, self.indices, self.indptr = total.shape, total.indices, total.indptr
        rows = total.indices
        cols = np.repeat(np.arange(total.shape[1]), np.diff(total.indptr))
        self.data = [np.asarray(sps.csr_matrix(A)[rows, cols]).ravel().astype(complex) for A in mats]

    def matrix(self, coefs) -> sps.csc_matrix:
        """Σ c_i A_i (sparse CSC, complex)."""
        data = sum(c * d for c, d in zip(coefs, self.data))
        return sps.csc_matrix((data, self.indices, self.indptr), shape=self.shape)


def _two_sided(x: np.ndarray, hs) -> np.ndarray:
    """Two-sided Fourier coefficients c_h = X_h / N of periodic samples ``x`` (N, …) at harmonics ``hs``
    (negative allowed): x(θ) = Σ_h c_h e^{i h θ / Θ}."""
    return np.fft.fft(x, axis=0)[np.asarray(hs, int) % x.shape[0]] / x.shape[0]


def coupling_tensor(cJ: np.ndarray, cC: np.ndarray, hs: np.ndarray, nus: np.ndarray) -> np.ndarray:
    """T[a, b] = Ĵ(h_a − h_b) + iν_b Ĉ(h_a − h_b) for a ≠ b, 0 for a = b: the coupling of harmonics h_b → h_a
    by a periodic stiffness J(θ) and damping C(θ) (their means excluded).

    Parameters
    ----------
    cJ, cC : (4K+1, m, m) two-sided Fourier coefficients at −2K … 2K [N/m …, N·s/m …]
    hs : (2K+1,) harmonics −K … K; nus : (2K+1,) their angular frequencies [rad/s]
    """
    K = (len(cJ) - 1) // 4
    d = hs[:, None] - hs[None, :] + 2 * K
    T = cJ[d] + 1j * nus[None, :, None, None] * cC[d]
    T[np.arange(len(hs)), np.arange(len(hs))] = 0.0
    return T


def coupled_harmonics(H: np.ndarray, T: np.ndarray, E: np.ndarray, u0: np.ndarray | None = None):
    """Harmonic balance of a linear periodic system condensed on m coordinates (Hill's method).

    The harmonics U_a (a over −K … K) of M ẅ + C̄ ẇ + K̄ w + ΔJ(t) w + ΔC(t) ẇ = e(t), seen through the
    dynamic compliances H_a = Z(ν_a)⁻¹ of the time-invariant part, solve
    U_a + H_a Σ_b T[a, b] U_b = H_a E_a + u0_a.

    Parameters
    ----------
    H : (n_h, m, m) compliances [m/N …]; T : (n_h, n_h, m, m) from :func:`coupling_tensor`
    E : (n_h, m) forcing harmonics [N …]; u0 : (n_h, m) responses to forces outside the m coordinates [m …]

    Returns ``(U, P)``: the harmonics (n_h, m) and the forcing P_a = E_a − Σ_b T[a, b] U_b seen by the
    time-invariant part (so that U_a = H_a P_a + u0_a).
    """
    nh, m = E.shape
    HT = H[:, None] @ T                                      # (n_h, n_h, m, m) blocks of A − I
    rhs = ((H @ E[:, :, None])[:, :, 0] + (0.0 if u0 is None else u0)).ravel()

    def matvec(x):
        X = x.reshape(nh, m)
        return (X + (HT @ X[None, :, :, None])[..., 0].sum(axis=1)).ravel()

    # GMRES on small batched products (the coupling is weak: a few iterations); a dense solve if it stalls.
    # Both exact to round-off; GMRES avoids the multi-threaded dense LAPACK call that is slow on a busy machine.
    op = spla.LinearOperator((nh * m, nh * m), matvec=matvec, dtype=complex)
    x, info = spla.gmres(op, rhs, rtol=1e-12, atol=0.0, restart=min(nh * m, 80), maxiter=20)
    if info != 0 or np.linalg.norm(matvec(x) - rhs) > 1e-10 * np.linalg.norm(rhs):
        A = np.eye(nh * m, dtype=complex) + HT.transpose(0, 2, 1, 3).reshape(nh * m, nh * m)
        x = np.linalg.solve(A, rhs)
    U = x.reshape(nh, m)
    return U, E - (T @ U[None, :, :, None])[..., 0].sum(axis=1)


def harmonic_sweep(state, speeds_rpm, lines=None, method: str = "periodic", n_coupled: int | None = None,
                   housing_erp: bool = True, quiet: bool = True, keep_solution: bool = False) -> HarmonicSweep:
    """Line amplitudes of every channel over ``speeds_rpm`` [1/min] (module docstring).

    Parameters
    ----------
    state : :class:`~gearbox_mbs.frequency.linearisation.LoadedState`
    speeds_rpm : drive speeds [1/min] (> 0)
    lines : list of :class:`Line` (default :func:`excitation_lines`)
    method : 'periodic' (default: harmonics −K … K of the excitation period solved together, coupled by the
        fluctuation of the mesh stiffness and damping) or 'first-order' (each line alone, about the mean mesh
        stiffness); lines beyond :data:`MAX_COUPLED` harmonics of the period (excitation periods of several mesh
        cycles: deviations that follow the shaft angles) use 'first-order'
    n_coupled : K [-] (default the highest line k + max(2, k/2): 6 for GMF harmonics 1–4, converged to < 0.2 %,
        validation/frequency_domain.md; at most N/4 for a grid of N points)
    housing_erp : with a housing, add the equivalent radiated power ``erp.housing`` [W]
    quiet : no progress bar
    keep_solution : also return ``sweep.solution[i]`` = (harmonics h, complex peak physical coordinates (n_h, n))
    """

    t0 = time.perf_counter()
    method = check_choice("method", method, METHODS)
    speeds = np.atleast_1d(np.asarray(speeds_rpm, float))
    for sp in speeds:
        check_real("speed_rpm", sp, 0.0, 1e5, lo_open=True, unit="1/min")
    lines = excitation_lines(state) if lines is None else list(lines)
    if not lines:
        raise ParameterError("lines", lines, "must hold at least one line of the excitation period")
    notes = []
    model = state.model
    n = model.n
    N = state.n_grid
    mc = state.mesh_coords
    nm = len(mc)
    ks = np.array([ln.k for ln in lines])
    P = float(state.period_rev)
    k_cap = min(N // 4, MAX_COUPLED)
    if method == "periodic" and (state.jacobians is None or ks.max() > k_cap):
        notes.append(f"lines up to harmonic {int(ks.max())} of an excitation period of {N} grid points: solved one "
                     f"by one ('first-order'; the coupled solution keeps at most {MAX_COUPLED} harmonics)")
        method = "first-order"
    periodic = method == "periodic"
    if periodic:
        k_hi = int(ks.max())
        K = min(max(k_hi + 2, -(-3 * k_hi // 2)), k_cap) if n_coupled is None else check_int("n_coupled", n_coupled,
                                                                                          k_hi, k_cap)
        hs = np.arange(-K, K + 1)
    else:
        K = 0
        hs = np.concatenate([-ks[::-1], ks])
    pos = {int(h): i for i, h in enumerate(hs)}
    nh = len(hs)
    diff = hs[:, None] - hs[None, :] + 2 * K                      # index of h_a − h_b in the gradient harmonics
    # Fourier coefficients of the static path, of its forces and (periodic) of the mesh Jacobians
    cW, cQk, cQd = (_two_sided(x, hs) for x in (state.w_m, state.q_k, state.q_d))
    cF = [(_two_sided(hm.force_k, hs), _two_sided(hm.force_d, hs)) for hm in state.halves]
    if periodic:
        dm = np.arange(-2 * K, 2 * K + 1)
        Jg = state.jacobians
        cEk = _two_sided(state.q_k + np.einsum("irc,ic->ir", Jg[0], state.w_m), hs)
        cEd = _two_sided(state.q_d + np.einsum("irc,ic->ir", Jg[1], state.w_m), hs)
        cJ = [_two_sided(Jg[p], dm) for p in range(3)]
        for c in cJ:
            c[2 * K] = 0.0                                      # the means are in Z (K̄_m, C̄_m)
        cG = [[_two_sided(g, dm) for g in (hm.grad_k, hm.grad_d, hm.grad_t)] for hm in state.halves]
    else:
        cG = [[g.mean(axis=0)[None] for g in (hm.grad_k, hm.grad_d, hm.grad_t)] for hm in state.halves]
    D = (model.C - model.G).tocsc()
    pat = _Pattern([model.K + state.scatter(state.k_mesh), state.scatter(state.k_mesh_d), model.M,
                    D + state.scatter(state.c_mesh), model.G])
    f_load = np.zeros(n)
    for key, sign in zip(model.load_nodes, model.load_signs):
        f_load[model.offsets[key] + PHI] += sign * model.scenario.torque
    E_m = np.zeros((n, nm), complex)
    E_m[mc, np.arange(nm)] = 1.0
    # outputs
    bearings = model.bearings
    h_obj = model.housing
    sensors, erp_op = {}, None
    if h_obj is not None:

        hrows = np.arange(min(model.seat_offsets.values()), n)
        sign = interface_sign(h_obj)
        for b in model.train.bearings:
            if b.seat not in sensors:
                node = sensor_node(h_obj, b.seat)
                sensors[b.seat] = h_obj.mode_basis[3 * node:3 * node + 3, :] * sign[None, :]
        if housing_erp:

            erp_op = SurfaceRadiation.of_housing(h_obj)
    d = model.offsets[model.drive_node] + PHI
    kp, kd = model.gains["k_p"], model.gains["k_d"]
    names = []
    for hm in state.halves:
        names += [f"mesh_force.{hm.name}", f"dte.{hm.name}"]
    for b in bearings:
        names += [f"bearing_force.{b.name}.{ax}" for ax in AXES]
    for seat in sensors:
        names += [f"housing_acc.{seat}.{ax}" for ax in AXES]
    names.append(f"torque.{model.drive_node[0]}")
    if erp_op is not None:
        names.append("erp.housing")
    out = {name: np.zeros((len(speeds), len(lines)), complex) for name in names}
    region_power, erp_peak, solution = {}, None, []
    U_all = np.zeros((len(speeds), len(hs), nm), complex)
    it = speeds
    if not quiet:
        from tqdm import tqdm
        it = tqdm(speeds, desc="harmonic", unit="speed")
    E_cols = np.concatenate([E_m, f_load[:, None]], axis=1)       # unit forces on the mesh coordinates, the load
    forms = erp_op.power_forms() if erp_op is not None else {}
    loudest = None                                                # (ERP [W], speed index, line index, q, ν)
    with serial_blas():        # small products and solves: two OpenBLAS threads only contend (gearbox_mbs.blas)
        for i, rpm in enumerate(it):
            om = rpm * math.pi / 30.0
            s = om / state.omega0
            nus = hs * om / P
            # X_h = Z(ν_h)⁻¹ [E_m, f_load]: every response below is a combination of these columns (E real, so
            # Z(−ν)⁻¹ r = conj(X_h) r for r on the mesh coordinates)
            X = {int(h): spla.splu(pat.matrix((1.0, s, -(h * om / P) ** 2, 1j * h * om / P, 1j * h * om / P * s)))
                 .solve(E_cols) for h in np.unique(np.abs(hs))}

            def response(h, pm, load=False):
                """Complex peak coordinates 2 Z(ν_h)⁻¹ (E_m pm [+ f_load])."""
                Xh = X[abs(h)] if h >= 0 else X[-h].conj()
                return 2.0 * (Xh[:, :nm] @ pm + (Xh[:, nm] if load else 0.0))

            if periodic:
                E = cEk + s * cEd
                T = coupling_tensor(cJ[0] + s * cJ[1], cJ[2], hs, nus)
                Hpos = np.stack([X[h][mc, :nm] for h in range(K + 1)])                   # H_h, h = 0 … K
                Hm = np.concatenate([Hpos[:0:-1].conj(), Hpos])                           # h = −K … K
                u0 = np.zeros((nh, nm), complex)
                u0[pos[0]] = X[0][mc, nm]
                U, Pm = coupled_harmonics(Hm, T, E, u0)
            else:
                Pm = cQk + s * cQd + cW @ state.mesh_stiffness(om).T
                U = np.zeros((nh, nm), complex)
            for j, ln in enumerate(lines):
                k = ln.k
                a_ = pos[k]
                nu = nus[a_]
                W = response(k, Pm[a_])                                                 # complex peak amplitudes
                if not periodic:
                    U[a_] = W[mc] / 2.0
                    U[pos[-k]] = U[a_].conj()
                for hm, (fk, fd), (gk, gd, gt) in zip(state.halves, cF, cG):
                    if periodic:          # F_k = F₀ + Σ_b ĝ(h_a − h_b)·(U_b − W_s,b) + iν_b ĝ_t(h_a − h_b)·U_b
                        dd = diff[a_]
                        F = (fk[a_] + s * fd[a_] + np.sum((gk + s * gd)[dd] * (U - cW)[:, hm.loc])
                             + np.sum((1j * nus)[:, None] * gt[dd] * U[:, hm.loc]))
                    else:
                        F = (fk[a_] + s * fd[a_] + (gk[0] + s * gd[0]) @ (U[a_] - cW[a_])[hm.loc]
                             + 1j * nu * (gt[0] @ U[a_][hm.loc]))
                    out[f"mesh_force.{hm.name}"][i, j] = 2.0 * F
                    out[f"dte.{hm.name}"][i, j] = hm.dte_row @ W[mc][hm.loc]
                for b in bearings:
                    u = W[b.node:b.node + 3] - (W[b.seat:b.seat + 3] if b.seat is not None else 0.0)
                    for c_, ax in enumerate(AXES):
                        out[f"bearing_force.{b.name}.{ax}"][i, j] = (b.stiffness[c_] + 1j * nu * b.damping[c_]) * u[c_]
                if h_obj is not None:
                    qh = W[hrows]
                    for seat, S in sensors.items():
                        acc = -nu * nu * (S @ qh)
                        for c_, ax in enumerate(AXES):
                            out[f"housing_acc.{seat}.{ax}"][i, j] = acc[c_]
                    if erp_op is not None:
                        sq = sign * qh
                        total = float(nu * nu * np.real(sq.conj() @ forms["total"] @ sq))
                        out["erp.housing"][i, j] = total
                        for reg, A in forms.items():
                            if reg != "total":
                                pw = float(nu * nu * np.real(sq.conj() @ A @ sq))
                                region_power[reg] = region_power.get(reg, 0.0) + pw
                        if loudest is None or total > loudest[0]:
                            loudest = (total, i, j, sq, nu)
                out[f"torque.{model.drive_node[0]}"][i, j] = -(kp + 1j * nu * kd) * W[d]
            U_all[i] = U
            if keep_solution:
                Wf = np.stack([response(int(k), Pm[a_], load=k == 0) for a_, k in enumerate(hs)])
                solution.append((hs.copy(), Wf))
    if loudest is not None:
        erp_peak = (loudest[1], loudest[2], erp_op.power(loudest[3], loudest[4]))
    lost, ratio = _contact_check(state, speeds, hs, U_all, cW)
    regions = {}
    if region_power:
        tot = sum(region_power.values())
        regions = {str(k): v / tot for k, v in sorted(region_power.items(), key=lambda kv: -kv[1])}
    return HarmonicSweep(speed_rpm=speeds, lines=lines, channels=out, contact_lost=lost,
                         min_slice_force_ratio=ratio, erp_regions=regions, erp_peak=erp_peak, solution=solution,
                         stats=dict(wall_s=time.perf_counter() - t0, method=method, coupled_harmonics=K,
                                    n_dof=n, grid=N, period_rev=str(state.period_rev), notes=notes))


def _contact_check(state, speeds, hs, U_all, cW):
    """Least dynamic slice force F_s,j(θ) + k_j(θ) B_j·y + c_j B_j·u̇ over the period (y = u − u_s the dynamic
    part of the mesh coordinates, at the harmonics ``hs``) of the slices loaded statically, at each speed."""
    P = float(state.period_rev)
    E = np.exp(1j * np.outer(state.theta / P, hs))                # (N, n_h)
    lost = np.zeros(len(speeds), bool)
    ratio = np.full(len(speeds), np.inf)
    nus = np.outer(np.asarray(speeds, float) * math.pi / 30.0 / P, hs)           # (n_s, n_h)
    for hm in state.halves:
        Fs = hm.slice_force                                  # (N, S)
        loaded = Fs > 1e-3 * max(float(Fs.max()), 1e-300)
        mean_f = float(Fs[loaded].mean()) if loaded.any() else 1.0
        BY = np.einsum("sc,ihc->ihs", hm.B, (U_all - cW[None])[:, :, hm.loc])     # (n_s, n_h, S)
        BU = np.einsum("sc,ihc->ihs", hm.B, U_all[:, :, hm.loc])
        Z = BY + 1j * hm.damping_coef * nus[:, :, None] * BU
        ns, nh, S = Z.shape
        dF = np.real(E @ Z.transpose(1, 0, 2).reshape(nh, ns * S)).reshape(-1, ns, S)     # (N, n_s, S)
        F = np.where(loaded[:, None, :], Fs[:, None, :] + hm.slice_stiffness[:, None, :] * dF, np.inf)
        m = F.min(axis=(0, 2))
        ratio = np.minimum(ratio, m / mean_f)
        lost |= m < 0.0
    return lost, ratio


def order_cut_figure(sweep: HarmonicSweep, channels=None, labels=None):
    """Order cuts: amplitude of each line against speed, one panel per channel group (its six loudest channels,
    four decades)."""
    import matplotlib.pyplot as plt

    labels = labels or [ln.label for ln in sweep.lines if ln.label.endswith("xGMF")]
    groups = {}
    for name in (channels or sweep.channels):
        groups.setdefault(name.split(".")[0], []).append(name)
    fig, axes = plt.subplots(len(groups), 1, figsize=(8.0, 2.7 * len(groups)), sharex=True, squeeze=False)
    units = {"mesh_force": "N", "dte": "m", "bearing_force": "N", "housing_acc": "m/s²", "torque": "N·m",
             "erp": "W"}
    for ax, (group, names) in zip(axes[:, 0], groups.items()):
        # the six loudest channels of the group that carry a signal (e.g. a floating bearing has no axial force)
        peak = {name: max(float(sweep.amplitude(name, lab).max()) for lab in labels) for name in names}
        shown = sorted((n for n in names if peak[n] > 0), key=lambda n: -peak[n])[:6]
        top = max([peak[n] for n in shown], default=1.0)
        for c, name in enumerate(sorted(shown, key=names.index)):
            for j, lab in enumerate(labels):
                y = sweep.amplitude(name, lab)
                ax.semilogy(sweep.speed_rpm, np.maximum(y, 1e-300), color=f"C{c}", ls=("-", "--", ":", "-.")[j % 4],
                            lw=1.1, label=f"{name.split('.', 1)[1]} {lab}")
        ax.set_ylim(1e-4 * top, 3.0 * top)            # four decades below the loudest line
        lost = sweep.contact_lost
        if lost.any():
            ax.fill_between(sweep.speed_rpm, 0, 1, where=lost, transform=ax.get_xaxis_transform(), color="0.85",
                            label="contact lost (linearisation ends)")
        ax.set_ylabel(f"{group} [{units.get(group, '')}]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6, ncol=4, loc="lower right", framealpha=0.6)
    axes[-1, 0].set_xlabel("drive speed [rpm]")
    fig.suptitle("Order cuts of the harmonic speed sweep (peak amplitudes)")
    fig.tight_layout()
    return fig


def colour_map_figure(sweep: HarmonicSweep, channel: str, natural_hz=None):
    """Speed–frequency map of one channel: every line's track coloured by its level in dB re its maximum,
    natural frequencies (if given) as horizontal lines."""
    import matplotlib.pyplot as plt

    A = np.abs(sweep.channels[channel])
    F = sweep.frequency_hz()
    db = 20 * np.log10(np.maximum(A, 1e-300) / max(float(A.max()), 1e-300))
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    S = np.repeat(sweep.speed_rpm[:, None], A.shape[1], axis=1)
    sc = ax.scatter(S.ravel(), F.ravel(), c=np.maximum(db.ravel(), -60), s=9, cmap="viridis", vmin=-60, vmax=0)
    if natural_hz is not None:
        for f in natural_hz:
            if f <= F.max() * 1.05:
                ax.axhline(f, color="0.5", lw=0.5, ls=":")
    fig.colorbar(sc, ax=ax, label=f"{channel} [dB re max]")
    ax.set_xlabel("drive speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_ylim(0, F.max() * 1.05)
    ax.set_title(f"Speed–frequency map: {channel}" + (" (dotted: natural frequencies)" if natural_hz is not None else ""))
    fig.tight_layout()
    return fig
