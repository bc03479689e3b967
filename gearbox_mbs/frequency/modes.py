"""Complex modes of the whole gearbox and the share of each component in their energy.

The system linearised about the loaded static state (:mod:`gearbox_mbs.frequency.linearisation`) at a drive
speed Ω, M ẅ + C ẇ + K w = 0 with C = D + (Ω/Ω₀) G₀ + C̄_m (damping, gyroscopics, mean mesh damping) and
K = K + K̄_m (mean loaded mesh stiffness), in first-order form::

    [0  I; −K  −C] x = λ [I  0; 0  M] x,     x = [φ; λ φ]

solved densely for small systems and by shift-invert Arnoldi (sparse LU of the state matrix) otherwise.
Natural frequency f = Im λ / 2π (damped), damping ratio ζ = −Re λ / |λ|; overdamped (real) roots are left out.

Energy shares of a mode φ (time averages over a cycle): strain ⟨U_c⟩ = ¼ Re φᴴ K_c φ and kinetic
⟨T_c⟩ = ¼ |λ|² Re φᴴ M_c φ of each component c — each shaft in bending (u_x, u_y, θ_x, θ_y), torsion (ε)
and axial motion (u_z), its gear halves included in its mass; each mesh (both halves, the mean mesh
stiffness); each bearing radial (with any tilt spring) and axial; the housing; the speed drive. The component
matrices add up to the model's K + K̄_m and M (:func:`component_matrices`). A share is (U_c + T_c) / (U + T).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from gearbox_mbs.errors import check_int, check_real
from gearbox_mbs.fem.shaft_fe import NODE_DOF, PHI, shaft_matrices, TX, TY, UX, UY, UZ
from gearbox_mbs.fem.vtu import save_vtu_atomic
from gearbox_mbs.mbs.builder import shaft_sections
from gearbox_mbs.mbs.housing import interface_sign, RAYLEIGH_DEFAULT, seat_coordinate_matrices

#: dense eigensolver up to this many coordinates (first-order form twice as large)
DENSE_MAX = 400
#: largest damping ratio of a root counted as an oscillating mode [-]
ZETA_MAX = 0.999
#: coordinate types of the shaft components
SHAFT_PARTS = {"bending": (UX, UY, TX, TY), "torsion": (PHI,), "axial": (UZ,)}


def complex_modes(M, C, K, n_modes: int, f_min_hz: float = 0.01, sigma: float = -1.0):
    """Lowest ``n_modes`` oscillating modes of M ẅ + C ẇ + K w = 0.

    Parameters
    ----------
    M, C, K : (n, n) sparse or dense [kg…, N·s/m…, N/m…]
    n_modes : modes wanted [-]
    f_min_hz : roots with Im λ ≤ 2π f_min are dropped (rigid-body), and those with ζ ≥ :data:`ZETA_MAX`
        (overdamped) [Hz]
    sigma : real shift of the sparse shift-invert [rad/s] (negative: never a root of a stable system)

    Returns
    -------
    lam : (m,) eigenvalues with Im λ > 0, ascending in Im λ [rad/s]; phi : (n, m) shapes, each scaled to a
    largest entry of 1 (real) [m, rad]
    """
    n_modes = check_int("n_modes", n_modes, 1, 100000)
    n = M.shape[0]
    if n <= DENSE_MAX:
        import scipy.linalg as sla

        Md, Cd, Kd = (A.toarray() if sps.issparse(A) else np.asarray(A, float) for A in (M, C, K))
        Z, I = np.zeros((n, n)), np.eye(n)
        lam, X = sla.eig(np.block([[Z, I], [-Kd, -Cd]]), np.block([[I, Z], [Z, Md]]))
        ok = np.isfinite(lam)
        lam, X = lam[ok], X[:, ok]
    else:
        lam, X = _sparse_roots(*(sps.csr_matrix(A) for A in (M, C, K)), n_modes, f_min_hz, sigma)
    keep = _oscillating(lam, f_min_hz)
    lam, phi = lam[keep], X[:n, keep]
    order = np.argsort(lam.imag)[:n_modes]
    lam, phi = lam[order], phi[:, order]
    big = np.argmax(np.abs(phi), axis=0)
    phi = phi / phi[big, np.arange(phi.shape[1])][None, :]
    return lam, phi


def _oscillating(lam: np.ndarray, f_min_hz: float) -> np.ndarray:
    """Roots of an oscillating mode: Im λ > 2π f_min and ζ = −Re λ/|λ| < :data:`ZETA_MAX` (overdamped roots
    are real; round-off gives them tiny imaginary parts)."""
    return (lam.imag > 2 * math.pi * f_min_hz) & (-lam.real < ZETA_MAX * np.abs(lam))


def _sparse_roots(M, C, K, n_modes: int, f_min_hz: float, sigma: float):
    """Roots λ = σ + 1/ν nearest σ by shift-invert Arnoldi (ARPACK, eigenvalues only) on the first-order form,
    then each shape by two steps of inverse iteration on (λ² M + λ C + K) (a block of random vectors per
    cluster of equal roots, e.g. the x/y pairs of isotropic bearings)."""
    n = M.shape[0]
    I = sps.identity(n, format="csr")
    A = sps.bmat([[None, I], [-K, -C]], format="csc")
    B = sps.bmat([[I, None], [None, M]], format="csc")
    lu = spla.splu((A - sigma * B).tocsc())
    op = spla.LinearOperator((2 * n, 2 * n), matvec=lambda x: lu.solve(B @ x), dtype=float)
    k = min(2 * n_modes + 8, 2 * n - 2)
    while True:
        lam = sigma + 1.0 / spla.eigs(op, k=k, which="LM", tol=0.0, return_eigenvectors=False)
        lam = lam[_oscillating(lam, f_min_hz)]
        if len(lam) >= n_modes or k >= 2 * n - 2:
            break
        k = min(2 * k, 2 * n - 2)
    lam = np.sort_complex(lam[np.argsort(np.abs(lam - sigma))][:n_modes])
    lam = lam[np.argsort(lam.imag)]
    phi = np.zeros((n, len(lam)), complex)
    rng = np.random.default_rng(12345)
    j = 0
    while j < len(lam):
        e = j + 1
        while e < len(lam) and abs(lam[e] - lam[j]) <= 1e-8 * abs(lam[j]):
            e += 1
        lu_j = spla.splu((lam[j] ** 2 * M + lam[j] * C + K).tocsc().astype(complex))
        X = rng.standard_normal((n, e - j)) + 0j
        for _ in range(2):
            X = np.linalg.qr(lu_j.solve(M @ X))[0]
        phi[:, j:e] = X
        j = e
    return lam, phi


def natural_frequencies(model, speed_rpm: float | None = None, n_modes: int = 24, f_min: float = 1.0) -> dict:
    """Undamped natural frequencies of a linear model (full FE system) at drive speed ``speed_rpm`` [1/min].

    Parameters
    ----------
    model : :class:`~gearbox_mbs.mbs.linear_model.LinearModel`; its matrices hold the meshes of law 'linear'
        at their mean stiffness (sliced meshes, nonlinear, are not in them)
    speed_rpm : drive speed [1/min]; ``None`` = the model's scenario speed, 0 = no gyroscopic terms
    n_modes : number of modes [-]; f_min : lowest frequency kept [Hz]

    Bearing, mesh and material damping left out, the gyroscopic terms kept (roots λ = ±i ω):
    :func:`complex_modes` of (M, s G₀, K). Returns ``f_hz`` (ascending) [Hz], ``energy`` (kinetic-energy shares
    ``lateral`` (u_x, u_y, θ_x, θ_y) / ``axial`` (u_z) / ``torsional`` (spin) per mode, :func:`motion_type_shares`)
    and ``n_dof``.
    """
    scale = 1.0 if speed_rpm is None else speed_rpm / model.scenario.speed_rpm
    lam, V = complex_modes(model.M, scale * model.G, model.K, n_modes, f_min_hz=f_min)
    return dict(f_hz=(lam.imag / (2 * math.pi)).tolist(), energy=motion_type_shares(model, V), n_dof=int(model.n))


def frequencies_over_speed(model, speeds_rpm, n_modes: int = 12) -> np.ndarray:
    """Undamped natural frequencies [Hz] (len(speeds_rpm), n_modes) of a linear model over drive speeds
    ``speeds_rpm`` [1/min], in ascending order at each speed (NaN where fewer modes exist):
    :func:`natural_frequencies` with the gyroscopic matrix scaled per speed."""
    out = np.full((len(speeds_rpm), n_modes), np.nan)
    for i, sp in enumerate(speeds_rpm):
        f = natural_frequencies(model, float(sp), n_modes)["f_hz"]
        out[i, :len(f)] = f
    return out


def motion_type_shares(model, V) -> list[dict]:
    """Kinetic-energy shares ``lateral`` / ``axial`` / ``torsional`` of the shaft coordinates per mode (columns of
    ``V``, shapes of ``model``'s coordinates) [-]."""
    n = model.M.shape[0]
    loc = np.full(n, -1)
    for o in model.offsets.values():
        loc[o:o + NODE_DOF] = np.arange(NODE_DOF)
    groups = dict(lateral=np.isin(loc, (UX, UY, TX, TY)), axial=loc == UZ, torsional=loc == PHI)
    M = model.M
    out = []
    for i in range(V.shape[1]):
        phi = V[:, i]
        tot = float(np.real(np.conj(phi) @ (M @ phi)))
        out.append({k: float(np.real(np.conj(np.where(m, phi, 0)) @ (M @ np.where(m, phi, 0)))) / tot
                    for k, m in groups.items()})
    return out


def _place(n, idx, A) -> sps.csr_matrix:
    A = sps.coo_matrix(A)
    idx = np.asarray(idx)
    return sps.csr_matrix((A.data, (idx[A.row], idx[A.col])), shape=(n, n))


def _select(n, idx) -> sps.csr_matrix:
    d = np.zeros(n)
    d[np.asarray(idx, int)] = 1.0
    return sps.diags(d, format="csr")


def component_matrices(state, omega: float | None = None) -> dict:
    """Strain and mass matrices of every component: name → (K_c, M_c) sparse (n, n) (None where it has none).

    Parameters
    ----------
    state : :class:`~gearbox_mbs.frequency.linearisation.LoadedState`
    omega : drive speed for the mean mesh stiffness [rad/s] (default: the state's Ω₀)
    """

    model = state.model
    train = model.train
    n = model.n
    om = state.omega0 if omega is None else omega
    out = {}
    for sh in train.shafts:
        z = model.layout.shaft_z[sh.name]
        Ks, _, _ = shaft_matrices(z, shaft_sections(train, sh.name, z), sh.damping_beta)
        o = model.offsets[(sh.name, 0)]
        idx = o + np.arange(Ks.shape[0])
        Kg = _place(n, idx, Ks)
        for part, types in SHAFT_PARTS.items():
            sel = _select(n, [o + NODE_DOF * i + t for i in range(len(z)) for t in types])
            out[f"shaft:{sh.name}/{part}"] = (sel @ Kg @ sel, sel @ model.M @ sel)
    for pair in dict.fromkeys(h.pair for h in state.halves):
        Kc = sps.csr_matrix((n, n))
        for h, hm in zip(state.halves, model.half_meshes):
            if h.pair == pair:
                Kc = Kc + _place(n, state.mesh_coords[h.loc], h.k_mean + (om / state.omega0) * h.k_mean_d)
                if hasattr(hm.law, "matrix_part"):       # a linear mesh: its constant part sits in the model's K
                    Kc = Kc + _place(n, state.mesh_coords[h.loc], hm.law.matrix_part()[0] * np.outer(hm.law.b, hm.law.b))
        out[f"mesh:{pair}"] = (Kc, None)
    tilt = {b.name: (b.k_tilt if b.k_tilt > 0 else 0.0) for b in train.bearings}
    for b in model.bearings:
        for part, axes in (("radial", (0, 1)), ("axial", (2,))):
            Kc = sps.csr_matrix((n, n))
            for ax in axes:
                k = float(b.stiffness[ax])
                if b.seat is None:
                    Kc = Kc + _place(n, [b.node + ax], [[k]])
                else:
                    Kc = Kc + _place(n, [b.node + ax, b.seat + ax], k * np.array([[1.0, -1.0], [-1.0, 1.0]]))
            if part == "radial" and tilt[b.name]:
                Kc = Kc + _place(n, [b.node + TX, b.node + TY], tilt[b.name] * np.eye(2))
            out[f"bearing:{b.name}/{part}"] = (Kc, None)
    if model.housing is not None:

        Mh, Kh, _ = seat_coordinate_matrices(model.housing, *RAYLEIGH_DEFAULT)
        idx = np.arange(min(model.seat_offsets.values()), n)
        out["housing"] = (_place(n, idx, Kh), _place(n, idx, Mh))
    d = model.offsets[model.drive_node] + PHI
    out["drive"] = (_place(n, [d], [[model.gains["k_p"]]]), None)
    return out


@dataclass
class Modes:
    """Modes of the linearised gearbox at one speed.

    Attributes
    ----------
    speed_rpm : drive speed [1/min]; lam : (m,) eigenvalues [rad/s]; shapes : (n, m) [m, rad]
    components : component names; strain, kinetic : (m, n_c) time-averaged energies [J per unit shape²]
    """

    speed_rpm: float
    lam: np.ndarray
    shapes: np.ndarray
    components: list
    strain: np.ndarray
    kinetic: np.ndarray
    notes: list = field(default_factory=list)

    @property
    def f_hz(self) -> np.ndarray:
        """Damped natural frequencies Im λ / 2π [Hz]."""
        return self.lam.imag / (2 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """ζ = −Re λ / |λ| [-]."""
        return -self.lam.real / np.abs(self.lam)

    def shares(self, kind: str = "energy") -> list:
        """Per mode {component: share} of 'energy' (strain + kinetic), 'strain' or 'kinetic' [-]."""
        E = {"energy": self.strain + self.kinetic, "strain": self.strain, "kinetic": self.kinetic}[kind]
        tot = E.sum(axis=1, keepdims=True)
        S = E / np.where(tot > 0, tot, 1.0)
        return [dict(zip(self.components, row.tolist())) for row in S]

    def dominant(self, kind: str = "energy") -> list:
        """(component, share) of the largest ``kind`` share ('energy', 'kinetic': what moves, 'strain': where it
        is stiff) of each mode."""
        return [max(sh.items(), key=lambda kv: kv[1]) for sh in self.shares(kind)]

    def as_dict(self) -> dict:
        """The JSON contract of ``gearbox-mbs modes``."""
        dom = self.dominant()
        return dict(speed_rpm=self.speed_rpm, f_hz=self.f_hz.tolist(), damping_ratio=self.damping_ratio.tolist(),
                    energy_shares=self.shares("energy"), strain_energy_shares=self.shares("strain"),
                    kinetic_energy_shares=self.shares("kinetic"), dominant=[c for c, _ in dom],
                    dominant_share=[s for _, s in dom], moving=[c for c, _ in self.dominant("kinetic")],
                    spring=[c for c, _ in self.dominant("strain")], components=list(self.components),
                    notes=list(self.notes))


def modal_energies(comps: dict, lam: np.ndarray, phi: np.ndarray) -> tuple:
    """(strain, kinetic) time-averaged energies (m, n_c) of shapes ``phi`` (n, m) with roots ``lam``."""
    names = list(comps)
    U = np.zeros((phi.shape[1], len(names)))
    T = np.zeros_like(U)
    w2 = np.abs(lam) ** 2
    for j, name in enumerate(names):
        Kc, Mc = comps[name]
        if Kc is not None:
            U[:, j] = 0.25 * np.real(np.einsum("im,im->m", phi.conj(), Kc @ phi))
        if Mc is not None:
            T[:, j] = 0.25 * w2 * np.real(np.einsum("im,im->m", phi.conj(), Mc @ phi))
    return U, T


def modes_at(state, speed_rpm: float | None = None, n_modes: int = 30) -> Modes:
    """Modes of the gearbox linearised about ``state`` at drive speed ``speed_rpm`` [1/min] (default: the
    state's), with energy shares (module docstring)."""
    om = state.omega0 if speed_rpm is None else check_real("speed_rpm", speed_rpm, 0.0, 1e5, unit="1/min") * math.pi / 30
    M, C, K = state.matrices(om)
    lam, phi = complex_modes(M, C, K, n_modes)
    comps = component_matrices(state, om)
    U, T = modal_energies(comps, lam, phi)
    notes = []
    if len(lam) < n_modes:
        notes.append(f"{len(lam)} oscillating modes found of the {n_modes} asked")
    return Modes(speed_rpm=om * 30 / math.pi, lam=lam, shapes=phi, components=list(comps), strain=U, kinetic=T,
                 notes=notes)


def write_modes_vtu(state, modes: Modes, path) -> object:
    """Mode shapes for ParaView: the shafts as polylines through their nodes (and the housing solid when the
    model has one), point fields ``mode_NN`` (real part of the shape at its largest-entry phase, scaled to a
    largest displacement of 1) and ``mode_NN_spin`` (spin deviation ε of the shaft nodes, same scale).

    Parameters
    ----------
    state : the loaded state; modes : :class:`Modes`; path : ``.vtu`` file

    Returns the written path; the frequencies [Hz] are stored as field data ``mode_frequencies_hz``.
    """
    import meshio


    model = state.model
    pts, cells, base = [], [], 0
    node_rows = []
    for sh in model.train.shafts:
        z = model.layout.shaft_z[sh.name]
        x0, y0 = sh.axis_xy
        pts.append(np.column_stack([np.full(len(z), x0), np.full(len(z), y0), z]))
        cells.append(np.column_stack([base + np.arange(len(z) - 1), base + np.arange(1, len(z))]))
        node_rows += [model.offsets[(sh.name, i)] for i in range(len(z))]
        base += len(z)
    node_rows = np.array(node_rows)
    n_shaft_pts = base
    h = model.housing
    blocks = [("line", np.vstack(cells))]
    if h is not None:
        pts.append(np.asarray(h.points, float))
        blocks.append(("tetra" if h.tets.shape[1] == 4 else "tetra10", np.asarray(h.tets) + n_shaft_pts))
        rows = np.arange(min(model.seat_offsets.values()), model.n)
        sign = interface_sign(h)
    P = np.vstack(pts)
    pd = {}
    for j in range(modes.shapes.shape[1]):
        phi = modes.shapes[:, j]
        u = np.zeros((len(P), 3))
        u[:n_shaft_pts] = np.real(phi[node_rows[:, None] + np.arange(3)[None, :]])
        spin = np.zeros(len(P))
        spin[:n_shaft_pts] = np.real(phi[node_rows + PHI])
        if h is not None:
            u[n_shaft_pts:] = np.real(h.nodal_displacement(sign * phi[rows]))
        scale = max(float(np.max(np.linalg.norm(u, axis=1))), 1e-300)
        pd[f"mode_{j + 1:02d}"] = u / scale
        pd[f"mode_{j + 1:02d}_spin"] = spin / scale
    mesh = meshio.Mesh(P, blocks, point_data=pd)
    mesh.field_data = {"mode_frequencies_hz": np.asarray(modes.f_hz, float)}
    return save_vtu_atomic(mesh, path)


def modes_figure(modes: Modes, n_show: int | None = None):
    """Bar chart of the energy shares of each mode (components coloured, frequency on the axis)."""
    import matplotlib.pyplot as plt

    sh = modes.shares()
    m = len(sh) if n_show is None else min(n_show, len(sh))
    names = [c for c in modes.components if max(s[c] for s in sh[:m]) >= 0.02]
    fig, ax = plt.subplots(figsize=(max(7.0, 0.32 * m + 3), 4.8))
    bottom = np.zeros(m)
    tab = plt.get_cmap("tab20")
    colours = [tab(i) for i in (*range(0, 20, 2), *range(1, 20, 2))]      # the dark shades first
    for k, c in enumerate(names):
        v = np.array([s[c] for s in sh[:m]])
        ax.bar(np.arange(m), v, bottom=bottom, color=colours[k % 20], label=c, width=0.8)
        bottom += v
    ax.bar(np.arange(m), 1 - bottom, bottom=bottom, color="0.85", label="other (< 2 % each)", width=0.8)
    ax.set_xticks(np.arange(m))
    ax.set_xticklabels([f"{f:.0f}" for f in modes.f_hz[:m]], rotation=90, fontsize=7)
    ax.set_xlabel("natural frequency [Hz]")
    ax.set_ylabel("share of modal energy [-]")
    ax.set_ylim(0, 1)
    ax.set_title(f"Gearbox modes at {modes.speed_rpm:.0f} rpm: energy by component")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig
