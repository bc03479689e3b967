"""The flexible housing in an Exudyn system: the Craig–Bampton model clamped at its base.

Two formulations of the same reduced model (``add_housing(..., formulation=...)``):

``"linear"`` (default) — a *fixed-base linear superelement*. The base never moves, so the housing needs
    no floating frame: its equations are M_r q̈ + C_r q̇ + K_r q = Ψᵀ F with constant matrices. They
    become the constant mass/stiffness/damping matrices of one ``ObjectGenericODE2`` acting on one
    ``NodeRigidBodyRxyz`` per bearing seat (its 6 coordinates = the seat-centre displacement [m] and the
    small rotation [rad] — to first order the rotation vector) and one ``NodeGenericODE2`` with the
    fixed-interface modal coordinates. The nodes carry no mass of their own; Exudyn needs no numerical
    differentiation (the Jacobian is K + γ/(βΔt)·C + M/(βΔt²), assembled from the constant matrices).
    Bearings attach to node markers at the seat centres, which are exact because every seat is an RBE2
    rigid interface.
``"ffrf"`` — Exudyn's ``ObjectFFRFreducedOrder`` with its frame fixed to ground (the general floating-frame
    body; numerically differentiated, 10–40× costlier per step in the gearbox).

Interface coordinates of ``exudyn.FEM`` (RBE2 static modes): per seat [u_x, u_y, u_z, r_x, r_y, r_z] with
nodal displacements u_i = u + (x_i − c) × r, i.e. r = −θ for a rotation vector θ (u_i = u + θ × (x_i − c)).
The linear formulation therefore uses q_CB = D q_nodes with D = diag(1, 1, 1, −1, −1, −1) per seat, so
that the seat-node coordinates *are* the physical seat displacements and rotations about the seat centre.

Usage (the gearbox builder)::

    from gearbox_mbs.fem.housing import load_housing
    from gearbox_mbs.mbs.housing import add_housing

    housing = load_housing("coarse")                 # or "full" or a mesh file
    h = add_housing(mbs, housing)                    # linear superelement, base clamped
    m = h.seat_markers["seat-input-fixed"]           # position marker at the seat centre → bearing connector
    h.add_acceleration_sensor("seat-input-fixed", "seat-input-fixed")   # end-face node above that seat
    h.add_acceleration_sensor("top", (0.4, 0.6, 0.0))                   # nearest surface node to a point
    ... mbs.Assemble(); exu.SolveDynamic(...) ...
    channels = h.channels()       # {"housing_acc.<sensor>.x": array, ...} [m/s²] (+ "time")

The housing mesh is in global coordinates (z = shaft axis, input shaft at x = y = 0, output shaft at
x = a, y = 0), so seat markers sit exactly where the bearing nodes of the shafts are.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from gearbox_mbs.errors import check_choice, check_real
from gearbox_mbs.fem.craig_bampton import ReducedHousing
from gearbox_mbs.mbs.matrices import sparse_container

AXES = ("x", "y", "z")
FORMULATIONS = ("linear", "ffrf")
#: modal damping ratio of every housing mode [-] when none is set (:func:`with_damping`): 2 % of critical, a
#: stated choice in the usual range of assembled metal structures with bolted joints (≈ 1–5 % of critical, the
#: joints dominating the material's ≈ 0.1 %; Harris' Shock and Vibration Handbook, Piersol & Paez eds., 6th ed.,
#: 2010, the chapter on damping of structures). The seed gives no housing damping; validation/seed002_study.md
#: gives the study's sensitivity at 1, 2 and 3 %.
HOUSING_DAMPING_RATIO = 0.02
#: Rayleigh (α [1/s], β [s]) used by both gearbox formulations: (None, None) = no Rayleigh damping, the housing
#: is damped modally with its :func:`damping_ratio` (a Rayleigh β = 1e-5 s would give ζ = πfβ: 0.8 % at 250 Hz)
RAYLEIGH_DEFAULT = (None, None)


def damping_ratio(housing: ReducedHousing):
    """Modal damping ratio(s) [-] of ``housing``: a float, or one per mode (ascending frequency, the last one
    for every higher mode); :data:`HOUSING_DAMPING_RATIO` unless set by :func:`with_damping`."""
    return (getattr(housing, "settings", None) or {}).get("modal_damping_ratio", HOUSING_DAMPING_RATIO)


def with_damping(housing: ReducedHousing, ratio) -> ReducedHousing:
    """A copy of ``housing`` whose modes are damped with ``ratio`` [-] (float, or a sequence: one per mode in
    ascending frequency, the last one for every higher mode; each in [0, 1))."""
    vals = np.atleast_1d(np.asarray(ratio, dtype=float))
    if vals.ndim != 1 or vals.size == 0:
        raise ValueError(f"ratio = {ratio!r} is invalid: need a damping ratio or a sequence of them")
    for v in vals:
        check_real("housing_damping_ratio", float(v), 0.0, 1.0, hi_open=True)
    value = float(vals[0]) if np.ndim(ratio) == 0 else [float(v) for v in vals]
    return dataclasses.replace(housing, settings={**(housing.settings or {}), "modal_damping_ratio": value})


def modal_damping_matrix(M: np.ndarray, K: np.ndarray, ratio) -> np.ndarray:
    """Damping matrix C = M Φ diag(2 ζᵢ ωᵢ) Φᵀ M that gives every undamped mode (K φ = ω² M φ, ΦᵀMΦ = I) of
    (M, K) the damping ratio ζᵢ [-] (float, or one per mode in ascending frequency, the last one repeated)."""
    w2, phi = scipy.linalg.eigh(K, M)
    omega = np.sqrt(np.clip(w2, 0.0, None))
    z = np.atleast_1d(np.asarray(ratio, dtype=float))
    z = z[np.minimum(np.arange(omega.size), z.size - 1)]
    mp = M @ phi
    C = (mp * (2.0 * z * omega)[None, :]) @ mp.T
    return 0.5 * (C + C.T)


def interface_sign(housing: ReducedHousing) -> np.ndarray:
    """(m,) signs D of the map q_CB = D q from physical seat coordinates to Craig–Bampton coordinates.

    +1 on seat translations and modal coordinates, −1 on the seat rotation coordinates (``exudyn.FEM``
    builds the RBE2 rotation modes as u_i = (x_i − c) × r, so r = −θ).
    """
    d = np.ones(housing.mode_basis.shape[1])
    for k in range(len(housing.seat_names)):
        d[6 * k + 3:6 * k + 6] = -1.0
    return d


def sensor_node(h: ReducedHousing, node_or_position) -> int:
    """Mesh node for a sensor.

    Parameters
    ----------
    h : the reduced housing
    node_or_position : int → that mesh node; (3,) position [m] → the nearest outer-surface node
        that belongs to no interface; seat name → the surface node nearest to the point 60 mm above the
        bore edge on the outer end face, (x_c, y_c + r_seat + 0.06 m, ±max|z|): where an accelerometer
        sits on a bearing housing
    """
    if isinstance(node_or_position, (int, np.integer)):
        n = int(node_or_position)
        if not 0 <= n < h.n_nodes:
            raise ValueError(f"node_or_position = {n} is invalid: mesh node must be in [0, {h.n_nodes - 1}]")
        return n
    if isinstance(node_or_position, str):
        name = node_or_position
        if name not in h.seat_names:
            raise ValueError(f"node_or_position = {name!r} is invalid: seat must be one of {list(h.seat_names)}")
        nodes = h.interface_nodes[name]
        c = h.interface_centres[name]
        r = float(np.max(np.hypot(*(h.points[nodes, :2] - c[:2]).T)))
        z_face = np.sign(c[2]) * float(np.max(np.abs(h.points[:, 2]))) if c[2] != 0 else c[2]
        target = np.array([c[0], c[1] + r + 0.06, z_face])
    else:
        target = np.asarray(node_or_position, dtype=float)
        if target.shape != (3,) or not np.all(np.isfinite(target)):
            raise ValueError(f"node_or_position = {node_or_position!r} is invalid: need a node index, "
                             "a seat name or a finite (x, y, z) position [m]")
    cand = np.unique(h.surface)
    interface = np.concatenate([h.interface_nodes[n] for n in h.interface_names])
    cand = np.setdiff1d(cand, interface)
    d = np.linalg.norm(h.points[cand] - target, axis=1)
    return int(cand[np.argmin(d)])


@dataclass
class HousingHandles:
    """Exudyn item numbers of an added housing and helpers for its sensors.

    Attributes
    ----------
    housing : the reduced housing data
    formulation : ``"linear"`` (fixed-base superelement) or ``"ffrf"``
    object_number : the ``ObjectGenericODE2`` (linear) or ``ObjectFFRFreducedOrder`` (ffrf)
    frame_node : the FFRF frame (Euler parameter) node (−1 for linear: there is no frame)
    modal_node : the generic ODE2 node of the fixed-interface modal coordinates (linear) or of all
        Craig–Bampton coordinates (ffrf)
    seat_markers : seat name → position marker at the seat centre, for translational bearings
        (linear: ``MarkerNodePosition`` on the seat node; ffrf: ``MarkerSuperElementPosition`` on 4 seat
        nodes with affine weights, exact for the rigid seat)
    seat_rigid_markers : seat name → rigid marker of the seat (position and rotation; linear:
        ``MarkerNodeRigid`` on the seat node; ffrf: ``MarkerSuperElementRigid`` over all seat nodes)
    seat_nodes : seat name → ``NodeRigidBodyRxyz`` of the seat (linear only)
    base_marker : position marker at the base centre (linear: on ground); fix_object : the joint fixing
        the FFRF frame to ground (−1 for linear: the base coordinates are removed)
    sensors : sensor name → (Exudyn sensor number, mesh node index)
    modal_sensor : sensor of the modal coordinates (``None`` until :meth:`add_modal_sensor`)
    """

    mbs: object
    housing: ReducedHousing
    object_number: int
    frame_node: int
    modal_node: int
    seat_markers: dict
    seat_rigid_markers: dict
    base_marker: int
    fix_object: int
    formulation: str = "ffrf"
    seat_nodes: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)
    modal_sensor: int | None = None
    _coordinate_sensors: dict = field(default_factory=dict, repr=False)

    # --- sensor positions -----------------------------------------------------------------------
    def sensor_node(self, node_or_position) -> int:
        """Mesh node for a sensor (:func:`sensor_node`)."""
        return sensor_node(self.housing, node_or_position)

    def _node_sensors(self, kind: str) -> list:
        """(linear) one stored SensorNode per superelement node (seats, then modal) of ``kind``."""
        import exudyn as exu
        import exudyn.itemInterface as eii

        if kind not in self._coordinate_sensors:
            ovt = {"q": exu.OutputVariableType.Coordinates, "q_tt": exu.OutputVariableType.Coordinates_tt}[kind]
            nodes = [self.seat_nodes[s] for s in self.housing.seat_names] + [self.modal_node]
            self._coordinate_sensors[kind] = [int(self.mbs.AddSensor(eii.SensorNode(
                nodeNumber=n, storeInternal=True, writeToFile=False, outputVariableType=ovt))) for n in nodes]
        return self._coordinate_sensors[kind]

    def _coordinate_history(self, kind: str) -> tuple[np.ndarray, np.ndarray]:
        """(linear) time [s] and Craig–Bampton coordinates (nt, m) (or their 2nd derivatives) after a solve."""
        data = [np.asarray(self.mbs.GetSensorStoredData(s)) for s in self._coordinate_sensors[kind]]
        n = min(len(d) for d in data)
        q = np.hstack([d[:n, 1:] for d in data])
        return data[0][:n, 0], q * interface_sign(self.housing)[None, :]

    def add_acceleration_sensor(self, name: str, node_or_position) -> int:
        """Add a stored acceleration sensor (global frame) at a housing mesh node.

        Parameters
        ----------
        name : sensor name; its channels become ``housing_acc.<name>.<x|y|z>`` [m/s²]
        node_or_position : mesh node index, position [m] or seat name (see :meth:`sensor_node`)

        Returns
        -------
        the Exudyn sensor number (linear: the modal-node acceleration sensor shared by all housing
        acceleration channels — a node's acceleration is rebuilt as Ψ_node · q̈ in :meth:`channels`)
        """
        import exudyn as exu
        import exudyn.itemInterface as eii

        if not isinstance(name, str) or not name or "." in name:
            raise ValueError(f"name = {name!r} is invalid: must be a non-empty string without '.'")
        if name in self.sensors:
            raise ValueError(f"name = {name!r} is invalid: sensor already exists")
        node = self.sensor_node(node_or_position)
        if self.formulation == "linear":
            s = self._node_sensors("q_tt")[-1]
        else:
            s = self.mbs.AddSensor(eii.SensorSuperElement(
                bodyNumber=self.object_number, meshNodeNumber=node, storeInternal=True, writeToFile=False,
                outputVariableType=exu.OutputVariableType.Acceleration, name=f"housing_acc.{name}"))
        self.sensors[name] = (int(s), node)
        return int(s)

    def add_modal_sensor(self) -> int:
        """Store the Craig–Bampton coordinates (for VTU time series, :func:`gearbox_mbs.fem.vtu.write_time_series_vtu`)."""
        import exudyn as exu
        import exudyn.itemInterface as eii
        if self.modal_sensor is None:
            if self.formulation == "linear":
                self.modal_sensor = self._node_sensors("q")[-1]
            else:
                self.modal_sensor = int(self.mbs.AddSensor(eii.SensorNode(
                    nodeNumber=self.modal_node, storeInternal=True, writeToFile=False,
                    outputVariableType=exu.OutputVariableType.Coordinates)))
        return self.modal_sensor

    def modal_history(self) -> tuple[np.ndarray, np.ndarray]:
        """(time [s], Craig–Bampton coordinates (nt, m)) stored by :meth:`add_modal_sensor` after a solve.

        The coordinates are those of ``housing.mode_basis`` (nodal displacements = mode_basis @ q) for
        both formulations.
        """
        if self.modal_sensor is None:
            raise ValueError("no modal sensor: call add_modal_sensor() before mbs.Assemble()")
        if self.formulation == "linear":
            return self._coordinate_history("q")
        d = np.asarray(self.mbs.GetSensorStoredData(self.modal_sensor))
        return d[:, 0], d[:, 1:]

    def channels(self) -> dict:
        """Stored sensor data after a solve: ``{"time": t, "housing_acc.<name>.<axis>": a}`` [s, m/s²]."""
        out = {}
        if self.formulation == "linear":
            if not self.sensors:
                return out
            t, qtt = self._coordinate_history("q_tt")
            out["time"] = t
            psi = self.housing.mode_basis
            for name, (_, node) in self.sensors.items():
                a = qtt @ psi[3 * node:3 * node + 3, :].T
                for k, ax in enumerate(AXES):
                    out[f"housing_acc.{name}.{ax}"] = a[:, k]
            return out
        for name, (s, _) in self.sensors.items():
            data = np.asarray(self.mbs.GetSensorStoredData(s))
            out.setdefault("time", data[:, 0])
            for k, ax in enumerate(AXES):
                out[f"housing_acc.{name}.{ax}"] = data[:, 1 + k]
        return out


def seat_coordinate_matrices(h: ReducedHousing, alpha: float | None = None, beta: float | None = None):
    """Mass, stiffness and damping of the clamped reduced housing in physical seat coordinates (per seat
    [u_x, u_y, u_z, θ_x, θ_y, θ_z] about the seat centre [m, rad], then the fixed-interface modal coordinates):
    q_CB = D q with D = :func:`interface_sign`.

    Parameters
    ----------
    h : the reduced housing
    alpha, beta : Rayleigh α [1/s], β [s]: damping α M + β K; both None (default) = modal damping, every mode
        of the base-clamped housing (seats free) at :func:`damping_ratio` (:func:`modal_damping_matrix`)
    """
    d = interface_sign(h)
    M = d[:, None] * 0.5 * (h.mass_reduced + h.mass_reduced.T) * d[None, :]
    K = d[:, None] * 0.5 * (h.stiffness_reduced + h.stiffness_reduced.T) * d[None, :]
    if alpha is None and beta is None:
        return M, K, modal_damping_matrix(M, K, damping_ratio(h))
    return M, K, (alpha or 0.0) * M + (beta or 0.0) * K


def _matrix_container(A):
    """Exudyn sparse ``MatrixContainer`` with every non-zero entry of ``A`` (rel_tol 0: nothing dropped)."""
    return sparse_container(A, rel_tol=0.0)


def add_housing(mbs, housing: ReducedHousing, mass_damping: float | None = RAYLEIGH_DEFAULT[0],
                stiffness_damping: float | None = RAYLEIGH_DEFAULT[1],
                name: str = "housing", show: bool = True, formulation: str = "linear") -> HousingHandles:
    """Add the reduced housing to ``mbs``, clamped at its base (see the module docstring).

    Parameters
    ----------
    mbs : Exudyn ``MainSystem``
    housing : from :func:`gearbox_mbs.fem.housing.load_housing`
    mass_damping : Rayleigh α [1/s] on the Craig–Bampton coordinates
    stiffness_damping : Rayleigh β [s]; both None (default) = modal damping at the housing's
        :func:`damping_ratio` (:data:`HOUSING_DAMPING_RATIO` = 2 % unless set by :func:`with_damping`)
    name : object name
    show : draw the housing surface in the Exudyn renderer (ffrf only; the linear superelement is not drawn)
    formulation : ``"linear"`` (fixed-base superelement with constant matrices; default) or ``"ffrf"``
        (``ObjectFFRFreducedOrder`` with the frame fixed) — the same equations for a fixed base

    Returns
    -------
    HousingHandles with ``.seat_markers`` (name → marker) and ``.add_acceleration_sensor``.
    """
    formulation = check_choice("formulation", formulation, FORMULATIONS)
    if mass_damping is not None:
        mass_damping = check_real("mass_damping", mass_damping, 0.0, 1.0e6)
    if stiffness_damping is not None:
        stiffness_damping = check_real("stiffness_damping", stiffness_damping, 0.0, 1.0)
    if formulation == "linear":
        return _add_linear(mbs, housing, mass_damping, stiffness_damping, name)
    return _add_ffrf(mbs, housing, mass_damping, stiffness_damping, name, show)


def _add_linear(mbs, h: ReducedHousing, alpha: float, beta: float, name: str) -> HousingHandles:
    """The fixed-base linear superelement: one ObjectGenericODE2 on 4 seat nodes + 1 modal node."""
    import exudyn.itemInterface as eii

    seats = h.seat_names
    if h.mode_basis.shape[1] != h.n_static + h.n_modes or h.n_static != 6 * len(seats):
        raise ValueError(f"housing: mode basis with {h.mode_basis.shape[1]} columns does not match "
                         f"{len(seats)} seats × 6 + {h.n_modes} modes")
    seat_nodes = {}
    for s in seats:
        c = [float(v) for v in h.interface_centres[s]]
        seat_nodes[s] = int(mbs.AddNode(eii.NodeRigidBodyRxyz(
            name=f"{name}:{s}", referenceCoordinates=c + [0.0, 0.0, 0.0],
            visualization=eii.VNodeRigidBodyRxyz(show=False))))
    nm = h.n_modes
    n_modal = mbs.AddNode(eii.NodeGenericODE2(name=f"NodeGeneric:{name}", numberOfODE2Coordinates=nm,
                                              referenceCoordinates=[0.0] * nm, initialCoordinates=[0.0] * nm,
                                              initialCoordinates_t=[0.0] * nm))
    M, K, C = seat_coordinate_matrices(h, alpha, beta)
    obj = mbs.AddObject(eii.ObjectGenericODE2(
        name=name, nodeNumbers=[seat_nodes[s] for s in seats] + [int(n_modal)],
        massMatrix=_matrix_container(M), stiffnessMatrix=_matrix_container(K),
        dampingMatrix=_matrix_container(C) if np.any(C) else None,
        visualization=eii.VObjectGenericODE2(show=False)))
    markers = {s: int(mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=seat_nodes[s], name=f"{name}:{s}")))
               for s in seats}
    rigid = {s: int(mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=seat_nodes[s], name=f"{name}:{s}:rigid")))
             for s in seats}
    base = h.interface_names[0]
    ground = mbs.AddObject(eii.ObjectGround(referencePosition=[0, 0, 0]))
    m_base = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, name=f"{name}:{base}",
                                                  localPosition=[float(v) for v in h.interface_centres[base]]))
    return HousingHandles(mbs=mbs, housing=h, object_number=int(obj), frame_node=-1, modal_node=int(n_modal),
                          seat_markers=markers, seat_rigid_markers=rigid, base_marker=int(m_base), fix_object=-1,
                          formulation="linear", seat_nodes=seat_nodes)


def _add_ffrf(mbs, h: ReducedHousing, mass_damping: float, stiffness_damping: float, name: str,
              show: bool) -> HousingHandles:
    """``ObjectFFRFreducedOrder`` whose frame (= the base interface) is fixed to ground.

    The first interface (the base) is the floating frame's reference: fixing the frame clamps the base.
    Each seat gets a position marker at the seat centre (``seat_markers``, for the bearing springs) and a
    rigid marker over all its bore nodes with area weights (``seat_rigid_markers``); both move with the
    (RBE2-rigid) seat.
    """
    import exudyn.itemInterface as eii

    n_m = h.mode_basis.shape[1]
    n_frame = mbs.AddNode(eii.NodeRigidBodyEP(name=f"NodeRigidBody:{name}",
                                              referenceCoordinates=[0, 0, 0, 1, 0, 0, 0]))
    n_modal = mbs.AddNode(eii.NodeGenericODE2(name=f"NodeGeneric:{name}", numberOfODE2Coordinates=n_m,
                                              referenceCoordinates=[0] * n_m, initialCoordinates=[0] * n_m,
                                              initialCoordinates_t=[0] * n_m))
    mc = _matrix_container
    d = interface_sign(h)
    C = d[:, None] * seat_coordinate_matrices(h, mass_damping, stiffness_damping)[2] * d[None, :]   # CB coords
    obj = mbs.AddObject(eii.ObjectFFRFreducedOrder(
        name=name, nodeNumbers=[n_frame, n_modal],
        massMatrixReduced=mc(h.mass_reduced), stiffnessMatrixReduced=mc(h.stiffness_reduced),
        dampingMatrixReduced=mc(C) if np.any(C) else [],
        modeBasis=h.mode_basis, referencePositions=h.points.ravel(),
        mass=h.total_mass, inertia=h.inertia_local, centerOfMass=h.chi_u,
        computeFFRFterms=True,
        **h.ffrf,
        visualization=eii.VObjectFFRFreducedOrder(show=show, triangleMesh=h.surface.tolist(),
                                                  color=[0.6, 0.6, 0.7, 0.5], showNodes=False)))

    markers, rigid = {}, {}
    for iname in h.interface_names:
        nodes, wts = centre_nodes(h.points, h.interface_nodes[iname], h.interface_centres[iname])
        markers[iname] = mbs.AddMarker(eii.MarkerSuperElementPosition(
            bodyNumber=obj, meshNodeNumbers=nodes.tolist(), weightingFactors=wts.tolist(), name=f"{name}:{iname}"))
        rigid[iname] = mbs.AddMarker(eii.MarkerSuperElementRigid(
            bodyNumber=obj, offset=[0.0, 0.0, 0.0], meshNodeNumbers=np.asarray(h.interface_nodes[iname]).tolist(),
            weightingFactors=np.asarray(h.interface_weights[iname]).tolist(), name=f"{name}:{iname}:rigid"))
    base = h.interface_names[0]
    ground = mbs.AddObject(eii.ObjectGround(referencePosition=[0, 0, 0]))
    m_ground = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0, 0, 0]))
    m_frame = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=n_frame))
    fix = mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[m_ground, m_frame], constrainedAxes=[1] * 6,
                                               name=f"{name}:fixed-base",
                                               visualization=eii.VObjectJointGeneric(show=False)))
    return HousingHandles(mbs=mbs, housing=h, object_number=int(obj), frame_node=int(n_frame),
                          modal_node=int(n_modal),
                          seat_markers={k: int(v) for k, v in markers.items() if k != base},
                          seat_rigid_markers={k: int(v) for k, v in rigid.items() if k != base},
                          base_marker=int(markers[base]), fix_object=int(fix), formulation="ffrf")


def centre_nodes(points: np.ndarray, nodes: np.ndarray, centre: np.ndarray, tol_m: float = 1e-9):
    """Up to 4 nodes of a rigid interface and affine weights whose weighted position is ``centre``.

    In the Craig–Bampton basis every interface moves rigidly, so Σ wᵢ (xᵢ + uᵢ) with Σ wᵢ = 1 and
    Σ wᵢ xᵢ = c is exactly the motion of the interface centre c — with 4 nodes instead of hundreds, which
    makes the (numerically differentiated) connector Jacobians in Exudyn 10–20× cheaper.

    Parameters
    ----------
    points : (n, 3) node coordinates [m]; nodes : interface node indices; centre : (3,) target [m]
    tol_m : allowed mismatch of the weighted position [m]

    Returns
    -------
    (node indices, weights); falls back to all nodes with least-squares weights if no 4 fit
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    p = points[nodes] - np.asarray(centre, float)
    pick = [int(np.argmax(np.linalg.norm(p, axis=1)))]
    pick.append(int(np.argmax(np.linalg.norm(p - p[pick[0]], axis=1))))
    d = p[pick[1]] - p[pick[0]]
    d /= np.linalg.norm(d)
    off = (p - p[pick[0]]) - np.outer((p - p[pick[0]]) @ d, d)
    pick.append(int(np.argmax(np.linalg.norm(off, axis=1))))
    nrm = np.cross(p[pick[1]] - p[pick[0]], p[pick[2]] - p[pick[0]])
    if np.linalg.norm(nrm) > 0:
        h4 = np.abs((p - p[pick[0]]) @ (nrm / np.linalg.norm(nrm)))
        if h4.max() > 1e-6 * np.linalg.norm(p, axis=1).max():
            pick.append(int(np.argmax(h4)))
    pick = list(dict.fromkeys(pick))
    for sel in (np.array(pick), np.arange(len(nodes))):
        A = np.vstack([p[sel].T, np.ones(len(sel))])
        w = np.linalg.lstsq(A, np.r_[0.0, 0.0, 0.0, 1.0], rcond=None)[0]
        if np.linalg.norm(p[sel].T @ w) <= tol_m and abs(w.sum() - 1) < 1e-12:
            return nodes[sel], w
    return nodes[sel], w
