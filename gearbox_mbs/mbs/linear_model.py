"""The linear-rotordynamic formulation of the gearbox: one sparse superelement with nonlinear mesh forces.

The same gear train as :func:`gearbox_mbs.mbs.builder.build_model` (same nodes, gear halves, bearings,
housing, mesh laws, drive and load), written in small-motion coordinates about the nominal spin::

    w = [u_x, u_y, u_z, θ_x, θ_y, ε] per shaft node,  then per housing seat [u, θ], then the housing modes

(ε = φ − φ_nom(t) the spin deviation). Its equations

    M ẅ + (D + G) ẇ + K w = Q_mesh(t, w, ẇ) + f_load(t) − α_nom(t) M r − (s(t) − 1) G ẇ

have constant sparse matrices — shafts as Timoshenko FE rotors (:mod:`gearbox_mbs.fem.shaft_fe`, the
linearisation of the nonlinear model's beams), rigid gear halves on their nodes, bearing springs (to ground
or to the housing seats), bearing tilt springs, the clamped Craig–Bampton housing, the PD speed drive as a
torsional spring-damper on ε, and the gyroscopic matrix G at the final speed. The sliced mesh laws
(:class:`gearbox_mbs.contact.mesh_force.SlicedHalfMesh`: both flanks, backlash, deviations, friction, damping) stay
the only nonlinear forces, with their analytic Jacobian. During a speed ramp, α_nom r is the nominal
angular acceleration of every node (r the speed ratios) and s(t) = Ω(t)/Ω_final scales the gyroscopic
terms. Left out against the nonlinear model: geometric (centrifugal) stiffening of the spinning beams and the
circulatory terms of rotating internal damping — estimated second order here; the measured agreement and the
differences still open are in validation/linear_formulation.md.

By default the structure is condensed (:func:`gearbox_mbs.fem.substructuring.craig_bampton`): the
coordinates of the gear-half, drive and load nodes — where the nonlinear and external forces act — are kept,
the rest of the FE shafts, bearings and housing is represented by its static modes and the fixed-interface
modes below ``cutoff_hz`` (default :data:`CUTOFF_HZ`); ``cutoff_hz=None`` integrates the full FE system.
Exudyn integrates it as one ``ObjectGenericODE2`` (sparse constant matrices + the mesh user functions) on
one ``NodeGenericODE2``; bearing forces and housing accelerations are recovered from the basis.
"""


from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sps

from gearbox_mbs.fem.shaft_fe import gyroscopic_matrix, NODE_DOF, PHI, shaft_matrices, TX, TY, UX, UZ
from gearbox_mbs.fem.substructuring import craig_bampton
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.train import GearTrain
from gearbox_mbs.mbs.builder import (check_coast_friction, check_seat, drive_gains, mesh_laws, shaft_sections,
                                     train_layout, TrainLayout)
from gearbox_mbs.mbs.housing import interface_sign, RAYLEIGH_DEFAULT, seat_coordinate_matrices
from gearbox_mbs.mbs.matrices import sparse_container
from gearbox_mbs.mbs.postprocess import add_load_and_centre_channels, add_mesh_channels, speed_nodes
from gearbox_mbs.mbs.solve import run_with_progress, settings_for, time_step

AXES = ("x", "y", "z")
#: default cut-off of the fixed-interface modes kept by the condensation [Hz] (≈ 10× the seed gearbox's 4×GMF;
#: convergence in validation/linear_formulation.md)
CUTOFF_HZ = 10000.0


@dataclass
class LinearBearing:
    """A bearing in the linear model: spring-damper between a shaft node and ground or a housing seat."""

    name: str
    node: int                       # first coordinate of the shaft node
    seat: int | None                # first coordinate of the seat (None: ground)
    stiffness: np.ndarray           # (3,) [N/m] along x, y, z
    damping: np.ndarray             # (3,) [N·s/m]


@dataclass(frozen=True)
class GearLoad:
    """An external load on a gear: ``function(t [s]) -> (F_x, F_y, F_z [N], M_x, M_y, M_z [N·m])`` on its centre
    in the global frame (M_z about +z acts on the spin; a herringbone gear's halves take half each), e.g. a
    rotating unbalance force or a torque ripple."""

    gear: str
    function: Callable[[float], Sequence[float]]


@dataclass
class LinearModel:
    """The assembled linear gearbox (matrices in small-motion coordinates) and what post-processing needs.

    Attributes
    ----------
    M, K, C : sparse (n, n) mass, stiffness and damping incl. the gyroscopic matrix at the final speed
    G : sparse (n, n) gyroscopic matrix at the final speed [N·m·s/rad]
    offsets : (shaft, node index) → first coordinate of that node
    seat_offsets : housing seat → first coordinate; modal_offset : first housing modal coordinate
    spin_ratio : (n,) speed ratio to the drive shaft on every spin coordinate, 0 elsewhere [-]
    """

    train: GearTrain
    scenario: Scenario
    layout: TrainLayout
    M: object
    K: object
    C: object
    G: object
    offsets: dict
    half_meshes: list
    bearings: list
    drive_node: tuple
    load_nodes: list
    load_signs: list
    spin_ratio: np.ndarray
    mesh_frequency: float
    gains: dict
    housing: object = None
    seat_offsets: dict = field(default_factory=dict)
    modal_offset: int = -1
    housing_sensors: dict = field(default_factory=dict)   # name → housing mesh node
    reduction: object = None                              # Reduction (None: the full FE system is integrated)
    gear_loads: list = field(default_factory=list)        # (coordinates (6,), share, function) per GearLoad half

    @property
    def n(self) -> int:
        """Number of physical coordinates."""
        return self.M.shape[0]

    @property
    def n_solved(self) -> int:
        """Number of integrated coordinates (reduced or physical)."""
        return self.n if self.reduction is None else self.reduction.n

    def solved_index(self, physical) -> np.ndarray:
        """Indices in the integrated coordinates of retained physical coordinates ``physical``."""
        physical = np.asarray(physical, int)
        if self.reduction is None:
            return physical
        pos = {int(c): k for k, c in enumerate(self.reduction.boundary)}
        return np.array([pos[int(c)] for c in physical], int)

    def solved_matrices(self) -> tuple:
        """(M, K, C, G) of the integrated coordinates (sparse CSR; projected once)."""
        if self.reduction is None:
            return self.M, self.K, self.C, self.G
        if getattr(self, "_solved", None) is None:
            self._solved = tuple(sps.csr_matrix(self.reduction.project(A)) for A in (self.M, self.K, self.C, self.G))
        return self._solved

    def physical(self, Q, rows) -> np.ndarray:
        """Physical coordinates ``rows`` over time (N, len(rows)) from integrated ones ``Q`` (N, n_solved)."""
        rows = np.asarray(rows, int)
        return Q[:, rows] if self.reduction is None else Q @ self.reduction.T[rows].T

    @property
    def ratios(self) -> dict:
        return self.layout.ratios

    @property
    def gear_half_nodes(self) -> dict:
        return self.layout.gear_half_nodes

    @property
    def info(self) -> dict:
        """Drive gains, inertias and node counts under the keys of the nonlinear model's ``info``."""
        g = self.gains
        return dict(J_drive_equivalent=g["J_drive_equivalent"], J_polar=g["J_polar"], mass=g["mass"],
                    drive_kp=g["k_p"], drive_kd=g["k_d"], n_nodes={k: len(v) for k, v in self.layout.shaft_z.items()})

    def block(self, key) -> np.ndarray:
        """The 6 coordinate indices of shaft node ``key`` = (shaft, node index)."""
        o = self.offsets[key]
        return np.arange(o, o + NODE_DOF)


def _add(rows, cols, vals, idx_r, idx_c, A):
    r, c = np.meshgrid(idx_r, idx_c, indexing="ij")
    rows.append(r.ravel())
    cols.append(c.ravel())
    vals.append(np.asarray(A, float).ravel())


def _sparse(parts, n):
    rows, cols, vals = parts
    if not rows:
        return sps.csr_matrix((n, n))
    return sps.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def assemble_linear_model(train: GearTrain, scenario: Scenario, housing=None, drive_frequency: float = 20.0,
                          drive_damping_ratio: float = 0.7, compiled: bool = True,
                          housing_damping: tuple[float, float] | None = None,
                          cutoff_hz: float | None = CUTOFF_HZ, loads: Sequence[GearLoad] = ()) -> LinearModel:
    """Assemble the linear formulation of ``train`` operated as ``scenario`` (pure numpy/scipy).

    Parameters
    ----------
    train, scenario : as :func:`gearbox_mbs.mbs.builder.build_model`
    housing : ``None`` (bearings to ground) or a reduced housing (:class:`~gearbox_mbs.fem.craig_bampton.ReducedHousing`)
    drive_frequency : natural frequency of the drive controller on the train inertia [Hz]
    drive_damping_ratio : damping ratio of the drive controller [-]
    compiled : evaluate the mesh laws with the numba kernel (same arithmetic as the numpy path)
    housing_damping : Rayleigh (α [1/s], β [s]) of the housing; None = modal damping at the housing's
        ``damping_ratio`` (:mod:`gearbox_mbs.mbs.housing`, default 2 % per mode)
    cutoff_hz : condense the structure onto the gear, drive and load nodes plus the fixed-interface modes
        below this frequency [Hz]; None = integrate the full FE system
    loads : external loads on gears (:class:`GearLoad`), besides the scenario's drive and load torques
    """


    check_coast_friction(train, scenario)
    layout = train_layout(train)
    offsets, o = {}, 0
    for sh in train.shafts:
        for i in range(len(layout.shaft_z[sh.name])):
            offsets[(sh.name, i)] = o
            o += NODE_DOF
    n_shaft = o
    seat_offsets, modal_offset, n = {}, -1, n_shaft
    if housing is not None:
        for s in housing.seat_names:
            seat_offsets[s] = n
            n += NODE_DOF
        modal_offset = n
        n += housing.n_modes
    Kp, Mp, Dp = ([], [], []), ([], [], []), ([], [], [])
    # shafts
    for sh in train.shafts:
        z = layout.shaft_z[sh.name]
        K, M, D = shaft_matrices(z, shaft_sections(train, sh.name, z), sh.damping_beta)
        idx = np.arange(offsets[(sh.name, 0)], offsets[(sh.name, 0)] + K.shape[0])
        for parts, A in ((Kp, K), (Mp, M), (Dp, D)):
            A = sps.coo_matrix(A)
            parts[0].append(idx[A.row])
            parts[1].append(idx[A.col])
            parts[2].append(A.data)
    # gear halves: rigid bodies on their nodes (mass on u, diametral inertia on the tilts, polar on ε)
    for key, node in layout.gear_half_nodes.items():
        o = offsets[node]
        m, jd, jp = layout.half_mass[key], layout.half_diametral[key], layout.half_polar[key]
        idx = o + np.arange(NODE_DOF)
        _add(*Mp, idx, idx, np.diag([m, m, m, jd, jd, jp]))
    # bearings
    bearings = []
    for b in train.bearings:
        o = offsets[layout.bearing_node(train, b)]
        k = np.array([b.radial_stiffness, b.radial_stiffness, b.k_axial], float)
        c = np.array([b.radial_damping, b.radial_damping, b.c_axial], float)
        seat = None
        if housing is not None:
            check_seat(b, housing)
            seat = seat_offsets[b.seat]
        for parts, v in ((Kp, k), (Dp, c)):
            for ax in range(3):
                if seat is None:
                    _add(*parts, [o + ax], [o + ax], [[v[ax]]])
                else:
                    _add(*parts, [o + ax, seat + ax], [o + ax, seat + ax], v[ax] * np.array([[1.0, -1.0], [-1.0, 1.0]]))
        for parts, v in ((Kp, b.k_tilt), (Dp, b.c_tilt)):
            if v > 0:
                _add(*parts, [o + TX, o + TY], [o + TX, o + TY], v * np.eye(2))
        bearings.append(LinearBearing(b.name, o, seat, k, c))
    # housing (clamped Craig–Bampton model in physical seat coordinates)
    if housing is not None:
        alpha, beta = housing_damping if housing_damping is not None else RAYLEIGH_DEFAULT
        Mh, Kh, Ch = seat_coordinate_matrices(housing, alpha, beta)
        idx = np.arange(n_shaft, n)
        for parts, A in ((Mp, Mh), (Kp, Kh), (Dp, Ch)):
            _add(*parts, idx, idx, A)
    # speed drive: T = −k_p ε − k_d ε̇ on the drive node
    gains = drive_gains(train, layout, drive_frequency, drive_damping_ratio)
    drive_node = layout.drive_node(train)
    d_phi = offsets[drive_node] + PHI
    _add(*Kp, [d_phi], [d_phi], [[gains["k_p"]]])
    _add(*Dp, [d_phi], [d_phi], [[gains["k_d"]]])
    M, K, D = _sparse(Mp, n), _sparse(Kp, n), _sparse(Dp, n)
    # gyroscopic matrix at the final speed (shaft coordinates only)
    spin_ratio = np.zeros(n)
    node_spin = np.zeros(n_shaft // NODE_DOF)
    for (shaft, i), o in offsets.items():
        spin_ratio[o + PHI] = layout.ratios[shaft]
        node_spin[o // NODE_DOF] = layout.ratios[shaft] * scenario.omega
    Gs = gyroscopic_matrix(M[:n_shaft, :n_shaft], node_spin)
    G = sps.block_diag([Gs, sps.csr_matrix((n - n_shaft, n - n_shaft))], format="csr") if n > n_shaft else Gs
    half_meshes, f_mesh = mesh_laws(train, scenario, layout, compiled=compiled)
    for hm in half_meshes:             # linear spur meshes: their constant spring-damper in the matrices
        if hasattr(hm.law, "matrix_part"):
            k_m, c_m = hm.law.matrix_part()
            idx = np.concatenate([offsets[hm.node1] + np.arange(NODE_DOF), offsets[hm.node2] + np.arange(NODE_DOF)])
            parts = ([], [], [])
            _add(*parts, idx, idx, np.outer(hm.law.b, hm.law.b))
            bb = _sparse(parts, n)
            K, D = (K + k_m * bb).tocsr(), (D + c_m * bb).tocsr()
    load_nodes = layout.load_nodes()
    reduction = None
    if cutoff_hz is not None:
        kept = sorted(set(layout.gear_half_nodes.values()) | {drive_node} | set(load_nodes))
        boundary = np.concatenate([offsets[key] + np.arange(NODE_DOF) for key in kept])
        reduction = craig_bampton(M, K, boundary, cutoff_hz)
    return LinearModel(train=train, scenario=scenario, layout=layout, M=M, K=K, C=(D + G).tocsr(), G=G,
                       offsets=offsets, half_meshes=half_meshes, bearings=bearings, drive_node=drive_node,
                       load_nodes=load_nodes, load_signs=layout.load_signs(), spin_ratio=spin_ratio,
                       mesh_frequency=f_mesh, gains=gains, housing=housing, seat_offsets=seat_offsets,
                       modal_offset=modal_offset, reduction=reduction,
                       gear_loads=_gear_loads(train, layout, offsets, loads))


def _gear_loads(train: GearTrain, layout: TrainLayout, offsets: dict, loads) -> list:
    """(first coordinate of the half's node, share, function) of every half of every loaded gear."""
    out = []
    for ld in loads:
        halves = [lab for lab, _, _ in train.gear(ld.gear).halves]
        for lab in halves:
            out.append((offsets[layout.gear_half_nodes[(ld.gear, lab)]], 1.0 / len(halves), ld.function))
    return out


def _nominal_acceleration(scenario: Scenario, t: float, h: float = 1e-6) -> float:
    """Nominal angular acceleration of the drive shaft at ``t`` [s] (central difference) [rad/s²]."""
    return (scenario.drive_reference(t + h)[1] - scenario.drive_reference(max(t - h, 0.0))[1]) / (t + h - max(t - h, 0.0))


class LinearForces:
    """Force and Jacobian user functions of the linear gearbox superelement (Exudyn conventions).

    ``force(t, w, ẇ)`` returns the right-hand side Q_mesh + f_load − α_nom M r − (s − 1) G ẇ (n,);
    ``jacobian(t, w, ẇ, f_q, f_qt)`` the sparse ``f_q ∂(−Q)/∂w + f_qt ∂(−Q)/∂ẇ``. With compiled laws all
    half-meshes are evaluated in one numba call (:func:`gearbox_mbs.contact.mesh_kernel.half_meshes_small`).
    """

    def __init__(self, model: LinearModel):
        self.model = model
        self.n = model.n_solved
        # meshes with a force beyond the constant matrices (a constant linear spring is all in the matrices)
        self._handles = [hm for hm in model.half_meshes if not getattr(hm.law, "constant", False)]
        self.meshes = [(hm.law, model.solved_index(np.concatenate([model.block(hm.node1), model.block(hm.node2)])))
                       for hm in self._handles]
        sc = model.scenario
        self.loads = [(int(model.solved_index([model.offsets[key] + PHI])[0]), sign)
                      for key, sign in zip(model.load_nodes, model.load_signs)]
        self.gear_loads = [(model.solved_index(o + np.arange(NODE_DOF)), share, fn) for o, share, fn in model.gear_loads]
        self.varying_speed = sc.speed_ramp_s > 0
        M, _, _, self.G = model.solved_matrices()
        red = model.reduction
        self.inertia_dir = None
        if self.varying_speed:
            r = model.spin_ratio if red is None else np.linalg.lstsq(red.T, model.spin_ratio, rcond=None)[0]
            self.inertia_dir = M @ r
        self.omega_final = sc.omega
        rr, cc = [], []
        for _, idx in self.meshes:
            r, c = np.meshgrid(idx, idx, indexing="ij")
            rr.append(r.ravel())
            cc.append(c.ravel())
        rows = np.concatenate(rr) if rr else np.zeros(0, int)
        cols = np.concatenate(cc) if cc else np.zeros(0, int)
        # CSR pattern of the mesh Jacobian, built once (meshes sharing a node add up through _slot)
        keys, self._slot = np.unique(rows * self.n + cols, return_inverse=True)
        self._indices = (keys % self.n).astype(np.int32)
        self._indptr = np.searchsorted(keys // self.n, np.arange(self.n + 1)).astype(np.int32)
        self._packed = self._pack() if self.meshes and all(law.compiled for law, _ in self.meshes) else None
        self._gap_cache = {}
        self.damping = None                       # dense C when the user function applies it (take_damping)
        if self._packed is not None:
            from gearbox_mbs.contact.mesh_kernel import announce_compile, half_meshes_small, slice_history

            announce_compile((half_meshes_small, slice_history))

    def _pack(self) -> dict:
        """Constant data of every half-mesh as padded arrays for the one-call kernel."""
        laws = [law for law, _ in self.meshes]
        H = len(laws)
        S = max(law.geometry.n_slices for law in laws)
        nk = max(law.stiffness.N for law in laws)
        fr = [law._fric_table for law in laws]
        nf = max([t.N for t in fr if t is not None] + [1])
        P = dict(idx=np.array([idx for _, idx in self.meshes], np.int64), B=np.zeros((H, S, 12)),
                 Bb=np.zeros((H, S, 12)), ktab=np.zeros((H, nk + 1, S)), kslope=np.zeros((H, nk, S)),
                 kn=np.zeros(H, np.int64), kcpr=np.zeros(H), has_fric=np.zeros(H, np.bool_),
                 ftab=np.zeros((H, nf + 1, 3 * S)), fslope=np.zeros((H, nf, 3 * S)), fn=np.ones(H, np.int64),
                 mu=np.zeros(H), bf=np.zeros((H, 12)), bh=np.zeros((H, 12)), bt=np.zeros((H, 12)), hb=np.zeros(H),
                 cr=np.zeros(H), ptab=np.zeros((H, nk + 1, S)), pslope=np.zeros((H, nk, S)), dB=np.zeros((H, 12)),
                 gaps=np.zeros((H, 6, S)), ratios=np.zeros((H, 2)), coef_gap=np.zeros(H, np.bool_),
                 gap_coef=np.zeros((H, 2, 5, S)))
        # gaps as harmonics of the spin angles are evaluated in the kernel; the others here per step (_set_gaps)
        for h, law in enumerate(laws):
            coef = getattr(law.gap, "coefficients", None)
            if coef is not None:
                P["coef_gap"][h] = True
                P["gap_coef"][h, :, :, :law.geometry.n_slices] = coef
        P["has_gap"] = [law.gap is not None and not P["coef_gap"][h] for h, law in enumerate(laws)]
        lay = self.model.layout
        for h, (law, hm) in enumerate(zip(laws, self._handles)):
            s = law.geometry.n_slices
            st = law.stiffness
            P["B"][h, :s], P["Bb"][h, :s] = law.B, law.Bb
            P["ktab"][h, :st.N + 1, :s], P["kslope"][h, :st.N, :s] = st.table, st.slope
            P["kn"][h], P["kcpr"][h] = st.N, st.cpr
            if law._fric_table is not None:
                ft = law._fric_table
                P["has_fric"][h], P["fn"][h] = True, ft.N
                for part in (0, 1, 2):               # f, h and f ζ weights, each padded to S columns
                    P["ftab"][h, :ft.N + 1, part * S:part * S + s] = ft.table[:, part * s:(part + 1) * s]
                    P["fslope"][h, :ft.N, part * S:part * S + s] = ft.slope[:, part * s:(part + 1) * s]
            P["mu"][h], P["bf"][h], P["bh"][h], P["bt"][h] = law.mu, law._bf, law._bh, law._bt
            P["dB"][h] = law._dB
            if law.contact_position is not None:         # the same phases as the stiffness table
                pt = law.contact_position
                if pt.N != st.N:
                    raise ValueError("contact_position needs as many table rows as the stiffness table")
                P["ptab"][h, :pt.N + 1, :s], P["pslope"][h, :pt.N, :s] = pt.table, pt.slope
            P["hb"][h], P["cr"][h] = law.half_backlash, law.damping_ratio_coef
            P["ratios"][h] = lay.ratios[hm.node1[0]], lay.ratios[hm.node2[0]]
        P["assume"] = laws[0].assume_mode
        return P

    def _kernel(self, t, q, q_t, want_jac, f_q=1.0, f_qt=0.0):
        from gearbox_mbs.contact.mesh_kernel import half_meshes_small

        P = self._packed
        th, om = self.model.scenario.drive_reference(t)
        pn, on = P["ratios"] * th, P["ratios"] * om
        for h, has in enumerate(P["has_gap"]):
            if has:
                law, idx = self.meshes[h]
                self._set_gaps(h, law, pn[h, 0] + q[idx[5]], pn[h, 1] + q[idx[11]])
        f = np.zeros(self.n)
        jac = np.empty((len(self.meshes), 12, 12)) if want_jac else np.empty((0, 12, 12))
        half_meshes_small(q, q_t, P["idx"], pn, on, P["B"], P["Bb"], P["ktab"], P["kslope"], P["kn"], P["kcpr"],
                          P["has_fric"], P["ftab"], P["fslope"], P["fn"], P["mu"], P["bf"], P["bh"], P["bt"], P["ptab"],
                          P["pslope"], P["dB"], P["hb"], P["cr"],
                          P["gaps"], P["coef_gap"], P["gap_coef"], want_jac, float(f_q), float(f_qt), P["assume"], f,
                          jac)
        return f, jac

    #: angle change [rad] below which the gaps are carried forward to first order from the last evaluation
    #: (the Newton iterations of one step move the angles by ≈ 1e-7 rad; the neglected second-order term is
    #: ≲ e Δφ² ≈ 1e-12 m for a 0.2 mm eccentricity)
    GAP_REUSE_RAD = 1e-4

    def _set_gaps(self, h: int, law, phi1: float, phi2: float) -> None:
        """The gaps of half-mesh ``h`` at the spin angles φ1, φ2 [rad] into the packed array: evaluated, or
        carried to first order from the last evaluation when both angles moved by < :data:`GAP_REUSE_RAD`."""
        s = law.geometry.n_slices
        g = self._packed["gaps"][h]
        last = self._gap_cache.get(h)
        if last is not None and abs(phi1 - last[0]) < self.GAP_REUSE_RAD and abs(phi2 - last[1]) < self.GAP_REUSE_RAD:
            d1, d2 = phi1 - last[0], phi2 - last[1]
            base = last[2]
            g[0, :s] = base[0] + base[1] * d1 + base[2] * d2
            g[3, :s] = base[3] + base[4] * d1 + base[5] * d2
            return
        gv = law._gaps(phi1, phi2)
        for k in range(6):
            g[k, :s] = gv[k]
        self._gap_cache[h] = (phi1, phi2, g[:, :s].copy())

    def speed_scale(self, t: float) -> float:
        """s(t) = Ω(t) / Ω_final [-]."""
        return self.model.scenario.drive_reference(t)[1] / self.omega_final if self.omega_final else 1.0

    def force(self, t, q, q_t) -> np.ndarray:
        q = np.asarray(q, float)
        q_t = np.asarray(q_t, float)
        if self._packed is not None:
            f = self._kernel(t, q, q_t, False)[0]
        else:
            f = np.zeros(self.n)
            for law, idx in self.meshes:
                f[idx] += law.force_small(t, q[idx], q_t[idx])
        if self.loads:
            T = self.model.scenario.load_torque(t)
            for i, sign in self.loads:
                f[i] += sign * T
        for idx, share, fn in self.gear_loads:
            f[idx] += share * np.asarray(fn(t), float)
        if self.varying_speed:
            f -= _nominal_acceleration(self.model.scenario, t) * self.inertia_dir
            f -= (self.speed_scale(t) - 1.0) * (self.G @ q_t)
        if self.damping is not None:
            f -= self.damping @ q_t
        return f

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        q = np.asarray(q, float)
        q_t = np.asarray(q_t, float)
        if self._packed is not None:
            vals = self._kernel(t, q, q_t, True, f_q, f_qt)[1].reshape(-1)
        else:
            vals = np.concatenate([law.jacobian_small(t, q[idx], q_t[idx], f_q, f_qt).ravel()
                                   for law, idx in self.meshes]) if self.meshes else np.zeros(0)
        data = np.bincount(self._slot, weights=vals, minlength=len(self._indices)) if vals.size else np.zeros(0)
        J = sps.csr_matrix((data, self._indices, self._indptr), shape=(self.n, self.n))
        if self.varying_speed and f_qt:
            J = J + (f_qt * (self.speed_scale(t) - 1.0)) * self.G
        if self.damping is not None and f_qt:
            J = J + f_qt * self._damping_sparse
        return J

    def take_damping(self, C) -> None:
        """Evaluate the damping force −C ẇ here (dense, one matrix–vector product per call) instead of in
        Exudyn: Exudyn's cost per step grows with the matrices' stored entries, and the condensed damping of a
        model with the flexible housing is dense (≈ 4.9 → 0.4 ms/step at 191 coordinates)."""
        self._damping_sparse = sps.csr_matrix(C)
        self.damping = self._damping_sparse.toarray()


#: share of stored entries above which the damping matrix is applied in the user function (:meth:`LinearForces.take_damping`)
DENSE_DAMPING_FILL = 0.2


def _drop_round_off(A, rel_tol: float = 1e-12):
    """A sparse copy of ``A`` without the entries below ``rel_tol`` × max|A| (round-off of the projection)."""
    A = sps.csr_matrix(A, copy=True)
    if A.nnz:
        A.data[np.abs(A.data) <= rel_tol * np.abs(A.data).max()] = 0.0
        A.eliminate_zeros()
    return A


def integrate_linear(model: LinearModel, solver, t_end: float, quiet: bool = False) -> dict:
    """Integrate the linear model with Exudyn up to ``t_end`` [s].

    Returns the raw output: ``time`` (N,), ``coordinates`` {(shaft, i) | seat | 'modes': (w (N, ·), ẇ (N, ·))},
    ``housing_acc`` (N, n_housing) second derivatives of the housing coordinates (or None), ``status``,
    ``message``, ``t_reached``, ``stats`` — as :func:`gearbox_mbs.mbs.solve.integrate`.
    """
    import exudyn as exu
    import exudyn.itemInterface as eii


    dt = time_step(model, solver)
    n_steps = int(round(t_end / dt))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = model.n_solved
    node = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n,
                                           initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    forces = LinearForces(model)
    M, K, C, _ = model.solved_matrices()
    # entries below 1e-12 of the largest are round-off of the projection; Exudyn's cost per step grows with the
    # stored entries, so a dense damping matrix goes to the user function
    C = _drop_round_off(C)
    damping = sparse_container(C, rel_tol=0.0)
    if C.nnz > DENSE_DAMPING_FILL * n * n:
        forces.take_damping(C)
        damping = None
    mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=[node], massMatrix=sparse_container(_drop_round_off(M), rel_tol=0.0),
        stiffnessMatrix=sparse_container(_drop_round_off(K), rel_tol=0.0), dampingMatrix=damping,
        forceUserFunction=lambda mbs_, t, item, q, q_t: forces.force(t, q, q_t),
        jacobianUserFunction=lambda mbs_, t, item, q, q_t, f_q, f_qt: forces.jacobian(t, q, q_t, f_q, f_qt),
        visualization=eii.VObjectGenericODE2(show=False)))
    ovt = exu.OutputVariableType
    kinds = [ovt.Coordinates, ovt.Coordinates_t] + ([ovt.Coordinates_tt] if model.housing_sensors else [])
    sensors = [mbs.AddSensor(eii.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False,
                                            outputVariableType=kind)) for kind in kinds]
    run = run_with_progress(mbs, settings_for(solver, n_steps, dt), n_steps, dt, quiet)
    data = [np.asarray(mbs.GetSensorStoredData(sn)) for sn in sensors]
    nt = min(len(d) for d in data)
    t = data[0][:nt, 0]
    Q, Q_t = data[0][:nt, 1:], data[1][:nt, 1:]
    wanted = set(model.gear_half_nodes.values()) | {model.drive_node} | set(model.load_nodes)
    wanted |= {key for key, o in model.offsets.items() if any(b.node == o for b in model.bearings)}
    coords = {key: (model.physical(Q, model.block(key)), model.physical(Q_t, model.block(key))) for key in wanted}
    housing_acc = None
    if model.housing is not None:
        rows = np.arange(min(model.seat_offsets.values()), model.n)
        for s_name, o in model.seat_offsets.items():
            coords[s_name] = (model.physical(Q, np.arange(o, o + NODE_DOF)), model.physical(Q_t, np.arange(o, o + NODE_DOF)))
        if model.housing_sensors:
            housing_acc = model.physical(data[2][:nt, 1:], rows)
    status, message = run["status"], run["message"]
    t_reached = float(t[-1]) if nt else 0.0
    if status == "ok" and t_reached < n_steps * dt - 0.5 * dt:
        status, message = "failed", "time integration stopped early"
    if status == "failed":
        message = f"{message} (time reached {t_reached:.6g} s of {n_steps * dt:.6g} s)"
    wall, cpu = run["wall_s"], run["cpu_s"]
    steps = int(max(nt - 1, 0))
    return dict(time=t, coordinates=coords, housing_acc=housing_acc, status=status, message=message,
                t_reached=t_reached, solver_output=run["solver_output"][-2000:],
                stats=dict(steps=steps, newton_iterations=run["newton_iterations"], jacobians=run["jacobians"],
                           wall_s=wall, cpu_s=cpu, dt=dt, ms_per_step=1e3 * wall / max(steps, 1),
                           cpu_ms_per_step=1e3 * cpu / max(steps, 1),
                           newton_per_step=run["newton_iterations"] / max(steps, 1), n_dof=model.n,
                           n_solved=model.n_solved))


def linear_channels(model: LinearModel, raw: dict) -> dict:
    """Channels of the results-file contract (docs/architecture.md) from :func:`integrate_linear`'s output."""
    t = raw["time"]
    co = raw["coordinates"]
    out = {}
    for hm in model.half_meshes:
        w1, wt1 = co[hm.node1]
        w2, wt2 = co[hm.node2]
        add_mesh_channels(out, hm, hm.law.channels_small(t, np.hstack([w1, w2]), np.hstack([wt1, wt2])))
    by_offset = {o: key for key, o in model.offsets.items()}
    seat_by_offset = {o: s for s, o in model.seat_offsets.items()}
    for b in model.bearings:
        w, wt = co[by_offset[b.node]]
        u, ut = w[:, UX:UZ + 1], wt[:, UX:UZ + 1]
        if b.seat is not None:
            ws, wst = co[seat_by_offset[b.seat]]
            u, ut = u - ws[:, :3], ut - wst[:, :3]
        F = u * b.stiffness + ut * b.damping
        for k, ax in enumerate(AXES):
            out[f"bearing_force.{b.name}.{ax}"] = F[:, k]
    om_nom = np.array([model.scenario.drive_reference(tt)[1] for tt in t])
    for shaft, key in speed_nodes(model).items():
        out[f"speed.{shaft}"] = model.ratios[shaft] * om_nom + co[key][1][:, PHI]
    wd, wtd = co[model.drive_node]
    out[f"torque.{model.drive_node[0]}"] = -model.gains["k_p"] * wd[:, PHI] - model.gains["k_d"] * wtd[:, PHI]
    add_load_and_centre_channels(out, model, t, lambda key: co[key][0][:, :3])
    if raw.get("housing_acc") is not None and model.housing_sensors:

        qtt = raw["housing_acc"] * interface_sign(model.housing)[None, :]      # Craig–Bampton coordinates
        psi = model.housing.mode_basis
        for name, node in model.housing_sensors.items():
            a = qtt @ psi[3 * node:3 * node + 3, :].T
            for k, ax in enumerate(AXES):
                out[f"housing_acc.{name}.{ax}"] = a[:, k]
    return out
