"""Build the Exudyn model of a parallel-axis gear train from :class:`~gearbox_mbs.inputs.train.GearTrain`.

Shafts: geometrically exact beams (``ObjectBeamGeometricallyExact``) on rigid-body nodes along global z
(Lie-group ``NodeRigidBodyRotVecLG`` by default, or ``NodeRigidBodyEP``; the node reference rotation maps the beam
axis, local x, onto z). Gear halves: rigid bodies
(``ObjectRigidBody``) on the shaft node at the half centre (annulus from the shaft/bore diameter to the
reference diameter); with ``GearOnShaft.attachment = 'face'`` the shaft under each half's face width is
tied to it (RBE2 penalty: stiffened elements), with ``hub_diameter`` the gear body stiffens the shaft over
the gear and joins the halves (:func:`shaft_sections`, shared with the linear formulation). Bearings: Cartesian spring-dampers (radial x, y and axial z) from the shaft node
to ground or to a housing seat marker, plus a tilt spring for non-self-aligning bearings. Meshes: one
``ObjectGenericODE2`` per helix half-mesh (:class:`gearbox_mbs.contact.mesh_force.SlicedHalfMesh`). Drive: a
PD speed controller on the drive shaft (:class:`gearbox_mbs.mbs.laws.SpeedDrive`); load: a torque on
the load shaft resisting its rotation (scenario torque > 0) or pushing it along (< 0: coast / overrun, the
meshes then close their backlash and run on the back flanks; the PD drive brakes). Coast needs friction = 0:
the Coulomb friction of :class:`~gearbox_mbs.contact.mesh_force.SlicedHalfMesh` acts on the drive flank only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from gearbox_mbs.contact.mesh_force import half_mesh_geometry, LinearSpurMesh, SlicedHalfMesh, TabulatedStiffness
from gearbox_mbs.errors import check_choice, ParameterError
from gearbox_mbs.geometry.deviations import (gaps_from_coefficients, half_normal_backlash, HalfDeviation,
                                             mounting_gap_coefficients, slice_gap_flanks, slice_gap_flanks_many)
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.slices import HelixSlices, normal_sign
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import ROTATION_NODES
from gearbox_mbs.inputs.train import FACE_TIE_FACTOR, GearTrain
from gearbox_mbs.mbs.housing import add_housing
from gearbox_mbs.mbs.laws import AxialTorque, CombinedLaw, SpeedDrive, TiltSpring
from gearbox_mbs.mbs.lie_group import LieGroupNodes, NU_REF_Z
from gearbox_mbs.mbs.shaft import nearest_node, node_positions, P_REF_Z, section_properties, ShaftDamping


@dataclass
class HalfMeshHandle:
    """One half-mesh in the model: its force law and the two gear nodes (shaft, node index)."""

    pair: str
    half: str
    law: SlicedHalfMesh
    node1: tuple[str, int]
    node2: tuple[str, int]
    object_number: int = -1


@dataclass
class Model:
    """A built Exudyn model and everything needed to run and post-process it."""

    SC: object
    mbs: object
    train: GearTrain
    scenario: Scenario
    shaft_nodes: dict                       # shaft → list of Exudyn node numbers
    shaft_z: dict                           # shaft → node z [m]
    ratios: dict                            # shaft → nominal speed ratio to the drive shaft [-]
    half_meshes: list
    gear_half_nodes: dict                   # (gear, half) → (shaft, node index)
    bearing_objects: dict                   # bearing → Exudyn object number
    drive: SpeedDrive
    drive_node: tuple[str, int]
    mesh_frequency: float                   # [Hz] at the final speed (first mesh)
    housing: object = None
    load_nodes: list = field(default_factory=list)       # (shaft, node index) per load
    load_signs: list = field(default_factory=list)       # signed share of the scenario torque per load
    info: dict = field(default_factory=dict)
    rotation_nodes: str = "euler-parameters"             # the shaft nodes' rotation coordinates (build_model)

    def node(self, shaft: str, index: int) -> int:
        return self.shaft_nodes[shaft][index]


def shaft_ratios(train: GearTrain, exact: bool = False) -> dict:
    """Nominal spin ratio of every shaft to the drive shaft (signed, from the mesh graph) [-]; ``exact``:
    as ``fractions.Fraction`` of the tooth counts."""
    from fractions import Fraction

    one = Fraction(1) if exact else 1.0
    ratios = {train.drive_shaft: one}
    changed = True
    while changed:
        changed = False
        for m in train.meshes:
            g1, g2 = train.gear(m.pinion), train.gear(m.gear)
            z1, z2 = g1.gear.teeth, g2.gear.teeth
            sign = one if g2.gear.internal else -one
            if g1.shaft in ratios and g2.shaft not in ratios:
                ratios[g2.shaft] = sign * ratios[g1.shaft] * (Fraction(z1, z2) if exact else z1 / z2)
                changed = True
            elif g2.shaft in ratios and g1.shaft not in ratios:
                ratios[g1.shaft] = sign * ratios[g2.shaft] * (Fraction(z2, z1) if exact else z2 / z1)
                changed = True
    for s in train.shafts:
        if s.name not in ratios:
            raise ValueError(f"shaft {s.name!r} is not connected to the drive shaft by meshes")
    return ratios


def _gear_half_mass(half, d_inner: float) -> tuple[float, float, float]:
    """Mass [kg], polar and diametral inertia [kg·m²] of a half as an annulus (inner d → reference d)."""
    d_ref = half.teeth * half.normal_module / math.cos(half.helix_angle)
    di = max(d_inner, half.bore_diameter)
    b = half.face_width
    rho = half.material.density
    m = rho * math.pi / 4 * (d_ref**2 - di**2) * b
    jp = m / 8 * (d_ref**2 + di**2)
    jd = jp / 2 + m * b * b / 12
    return m, jp, jd


def _end_far_from_gears(train: GearTrain, shaft_name: str) -> float:
    sh = train.shaft(shaft_name)
    zg = [g.z for g in train.gears if g.shaft == shaft_name] or [0.5 * (sh.z_start + sh.z_end)]
    zc = float(np.mean(zg))
    return sh.z_start if abs(sh.z_start - zc) >= abs(sh.z_end - zc) else sh.z_end


@dataclass
class TrainLayout:
    """Where everything sits on the shafts, shared by the nonlinear and the linear formulation.

    Attributes
    ----------
    ratios : shaft → nominal spin ratio to the drive shaft [-]
    shaft_z : shaft → node positions along the axis [m]
    gear_half_nodes : (gear, half) → (shaft, node index)
    half_mass, half_polar, half_diametral : (gear, half) → mass [kg], polar and diametral inertia [kg·m²]
        of the half as an annulus from the shaft diameter to the reference diameter (or as given on the
        :class:`~gearbox_mbs.inputs.train.GearOnShaft`)
    drive_z : axial position of the drive [m]
    loads : (shaft, z [m], share [-]) per load
    """

    ratios: dict
    shaft_z: dict
    gear_half_nodes: dict
    half_mass: dict
    half_polar: dict
    half_diametral: dict
    drive_z: float
    loads: list

    def bearing_node(self, train: GearTrain, bearing) -> tuple[str, int]:
        """(shaft, node index) of a bearing."""
        return bearing.shaft, nearest_node(self.shaft_z[bearing.shaft], bearing.z)

    def drive_node(self, train: GearTrain) -> tuple[str, int]:
        return train.drive_shaft, nearest_node(self.shaft_z[train.drive_shaft], self.drive_z)

    def load_nodes(self) -> list:
        """(shaft, node index) per load."""
        return [(ls, nearest_node(self.shaft_z[ls], lz)) for ls, lz, _ in self.loads]

    def load_signs(self) -> list:
        """Signed share of the scenario torque per load: torque > 0 resists the rotation of that shaft."""
        return [-math.copysign(1.0, self.ratios[ls]) * share for ls, _, share in self.loads]


def train_layout(train: GearTrain) -> TrainLayout:
    """Node positions, gear-half nodes and masses, drive and load positions of ``train``."""
    ratios = shaft_ratios(train)
    drive_z = train.drive_z if train.drive_z is not None else _end_far_from_gears(train, train.drive_shaft)
    loads = [(ls, z if z is not None else _end_far_from_gears(train, ls), share)
             for ls, z, share in zip(train.load_shafts, train.load_positions, train.shares)]
    shaft_z = {}
    for sh in train.shafts:
        req = [b.z for b in train.bearings if b.shaft == sh.name]
        for g in train.gears:
            if g.shaft == sh.name:
                req += [zc for _, _, zc in g.halves]
                if g.attachment == "face" or g.hub_diameter is not None:
                    req += [zc + e * 0.5 * h.face_width for _, h, zc in g.halves for e in (-1, 1)]
        if sh.name == train.drive_shaft:
            req.append(drive_z)
        req += [z for ls, z, _ in loads if ls == sh.name]
        shaft_z[sh.name] = node_positions(sh, req)
    nodes, mass, polar, diametral = {}, {}, {}, {}
    for g in train.gears:
        sh = train.shaft(g.shaft)
        for label, half, zc in g.halves:
            nodes[(g.name, label)] = (g.shaft, nearest_node(shaft_z[g.shaft], zc))
            if g.body_given:
                m, jp, jd = g.half_inertia()
            else:
                m, jp, jd = _gear_half_mass(half, sh.segment_at(zc).outer_diameter)
            mass[(g.name, label)], polar[(g.name, label)], diametral[(g.name, label)] = m, jp, jd
    return TrainLayout(ratios=ratios, shaft_z=shaft_z, gear_half_nodes=nodes, half_mass=mass, half_polar=polar,
                       half_diametral=diametral, drive_z=float(drive_z), loads=loads)


def shaft_sections(train: GearTrain, shaft_name: str, z: np.ndarray) -> list:
    """Section data (:func:`section_properties`) of each element between the nodes ``z`` [m], with the gear
    attachment of :class:`~gearbox_mbs.inputs.train.GearOnShaft`: under a gear with ``hub_diameter`` the
    stiffness of the shaft-and-hub section (its extra mass in the gap only), under a face-attached half
    :data:`~gearbox_mbs.inputs.train.FACE_TIE_FACTOR` × the stiffness (and so × the shaft's β K damping)."""
    sh = train.shaft(shaft_name)
    gears = [g for g in train.gears if g.shaft == shaft_name]
    out = []
    for e in range(len(z) - 1):
        zm = 0.5 * (z[e] + z[e + 1])
        seg = sh.segment_at(zm)
        sp = section_properties(seg, sh)
        for g in gears:
            lo, hi = g.extent
            if not lo < zm < hi:
                continue
            under_face = [h for _, h, zc in g.halves if abs(zm - zc) < 0.5 * h.face_width]
            if g.hub_diameter is not None and g.hub_diameter > seg.outer_diameter:
                hub = section_properties(replace(seg, outer_diameter=g.hub_diameter), sh)
                keep = ("mass_per_length", "inertia") if under_face else ()
                sp = {**hub, **{k: sp[k] for k in keep}}
            if under_face and g.attachment == "face":
                sp = {**sp, "stiffness": FACE_TIE_FACTOR * sp["stiffness"]}
        out.append(sp)
    return out


def check_coast_friction(train: GearTrain, scenario: Scenario):
    """Coast (negative torque) needs frictionless meshes: friction is modelled on the drive flank only."""
    if scenario.torque < 0:
        for m in train.meshes:
            if m.friction != 0.0:
                raise ParameterError(f"mesh {m.name!r} friction", m.friction,
                                     f"must be 0 with a coast (negative) scenario torque ({scenario.torque:g} N·m): "
                                     "tooth friction is modelled on the drive flank only, the coast flank "
                                     "would run frictionless")


def mesh_laws(train: GearTrain, scenario: Scenario, layout: TrainLayout, compiled: bool = True):
    """The sliced force law of every helix half-mesh and the mesh frequency of the first mesh.

    Returns ``(handles, f_mesh)``: a list of :class:`HalfMeshHandle` (law and gear nodes) and the mesh
    frequency at the final speed [Hz].
    """
    ratios = layout.ratios

    def nominal_for(shaft1, shaft2):
        r1, r2 = ratios[shaft1], ratios[shaft2]

        def nominal(t):
            th, om = scenario.drive_reference(t)
            return r1 * th, r2 * th, r1 * om, r2 * om
        return nominal

    half_meshes = []
    f_mesh = None
    for m in train.meshes:
        pair = train.gear_pair(m)
        geom = pair_geometry(pair)
        g1, g2 = train.gear(m.pinion), train.gear(m.gear)
        if g2.gear.internal:
            raise ValueError(f"mesh {m.name!r}: internal meshes are not supported by the Exudyn builder yet")
        s1, s2 = train.shaft(g1.shaft), train.shaft(g2.shaft)
        drive_sign = 1 if ratios[g1.shaft] * scenario.omega > 0 else -1
        z1 = g1.gear.teeth
        fm = abs(ratios[g1.shaft]) * scenario.speed_rpm / 60.0 * z1
        f_mesh = fm if f_mesh is None else f_mesh
        if m.law == "linear":
            half_meshes.append(_linear_spur_law(m, geom, (g1, g2), (s1, s2), drive_sign, layout,
                                                nominal_for(g1.shaft, g2.shaft)))
            continue
        iso = iso6336_stiffness(pair, geometry=geom)
        k_half = iso.k_mean * m.stiffness_scale
        bn = half_normal_backlash(geom, m.backlash)
        halves1 = {lab: (h, zc) for lab, h, zc in g1.halves}
        halves2 = {lab: (h, zc) for lab, h, zc in g2.halves}
        devs = tuple(scenario.deviations.get(m.name, ()))
        for lab in halves1:
            h1, zc1 = halves1[lab]
            h2, zc2 = halves2[lab]
            hand_s = normal_sign(geom, h1.hand, drive_sign)
            phase_offset = m.stagger if (lab == "R") else 0.0
            slices = HelixSlices(geom, m.slices_per_half, k_half, hand_s, phase_offset,
                                 "constant" if m.stiffness_shape == "mean" else m.stiffness_shape)
            S = slices.n_slices
            dphase = drive_sign * z1 / (2 * math.pi)     # mesh cycles per rad of the pinion (signed)
            if m.stiffness_shape == "mean":
                stiffness = TabulatedStiffness(np.full((2, S), k_half / S), dphase)
            else:
                stiffness = TabulatedStiffness.from_function(slices.stiffness_table, S, dphase)
            hdevs = tuple(d for d in devs if d.half == lab)
            gap = _gap_function(hdevs, lab, slices, dphase, drive_sign) if hdevs else None
            c1 = np.array([s1.axis_xy[0], s1.axis_xy[1], zc1])
            c2 = np.array([s2.axis_xy[0], s2.axis_xy[1], zc2])
            hg = half_mesh_geometry(c1, c2, drive_sign, geom.alpha_wt, geom.beta_b, hand_s, 0.5 * geom.dw1,
                                    slices.zeta, ra1=0.5 * geom.da1, ra2=0.5 * geom.da2, rb1=geom.rb1,
                                    rb2=geom.rb2, r_w2=0.5 * geom.dw2, p_bt=geom.p_bt,
                                    phase=slices.slice_phase(0.0), teeth1=drive_sign * z1)
            # mesh damping: c_n = 2ζ √(k_n m_e) / cos β_b with m_e of the two halves on the line of action
            J1 = layout.half_polar[(g1.name, lab)]
            J2 = layout.half_polar[(g2.name, lab)]
            m_e = 1.0 / (geom.rb1**2 / J1 + geom.rb2**2 / J2)
            c_ratio = 2 * m.damping_ratio * math.sqrt(m_e / k_half) / math.cos(geom.beta_b)
            position = None
            if m.contact_point == "load":
                position = TabulatedStiffness(load_centroid_table(slices, hg.s_start, geom.p_bt, stiffness.N),
                                              dphase)
            law = SlicedHalfMesh(hg, stiffness, gap, P_REF_Z, P_REF_Z, nominal_for(g1.shaft, g2.shaft),
                                 damping_ratio_coef=c_ratio, half_backlash=bn, mu=m.friction,
                                 s_eps=m.friction_smoothing, spin_sign=float(drive_sign), compiled=compiled,
                                 jacobian_assumes_contact=True, coast=scenario.torque < 0,
                                 contact_position=position)
            half_meshes.append(HalfMeshHandle(m.name, lab, law, layout.gear_half_nodes[(g1.name, lab)],
                                              layout.gear_half_nodes[(g2.name, lab)]))
    return half_meshes, float(f_mesh or 0.0)


def load_centroid_table(slices: HelixSlices, s_start: float, p_bt: float, n_table: int) -> np.ndarray:
    """Load-weighted contact position of every slice along the transverse line of action [m] from the pitch
    point, (n_table, S) at the mesh phases i / n_table: s̄_j = s_start + p_bt Σ_m f(u_m) u_m / Σ_m f(u_m), u_m the
    positions of the teeth in contact in base pitches from the start of contact ``s_start`` [m] and f their
    single-pair stiffness shape (the load share of each pair at a common deflection); ``p_bt`` [m]."""
    u = slices.contact_centroid(np.arange(n_table) / n_table)            # (n_table, S) [base pitches]
    return s_start + p_bt * u


def _linear_spur_law(mesh, geom, gears, shafts, drive_sign: int, layout: TrainLayout, nominal) -> HalfMeshHandle:
    """The bilateral linear spring of a spur mesh of law 'linear' (:class:`~gearbox_mbs.contact.mesh_force.LinearSpurMesh`)
    at the pitch point, as the handle of its one half; damping c = 2ζ √(k m_eq), m_eq of the two gears'
    polar inertias on the line of action."""

    (lab, _, zc1), = gears[0].halves
    (_, _, zc2), = gears[1].halves
    c1 = np.array([shafts[0].axis_xy[0], shafts[0].axis_xy[1], zc1])
    c2 = np.array([shafts[1].axis_xy[0], shafts[1].axis_xy[1], zc2])
    z1 = gears[0].gear.teeth
    hg = half_mesh_geometry(c1, c2, drive_sign, geom.alpha_wt, 0.0, 1, 0.5 * geom.dw1, np.zeros(1), rb1=geom.rb1,
                            rb2=geom.rb2, r_w2=0.5 * geom.dw2, p_bt=geom.p_bt, teeth1=drive_sign * z1)
    table = mesh.stiffness_table if mesh.stiffness_table is not None else (mesh.linear_stiffness,) * 2
    stiffness = TabulatedStiffness(np.asarray(table, float)[:, None], drive_sign * z1 / (2 * math.pi))
    J1, J2 = layout.half_polar[(gears[0].name, lab)], layout.half_polar[(gears[1].name, lab)]
    m_e = 1.0 / (geom.rb1**2 / J1 + geom.rb2**2 / J2)
    law = LinearSpurMesh(hg, stiffness, nominal, damping_ratio=mesh.damping_ratio, equivalent_mass=m_e)
    return HalfMeshHandle(mesh.name, lab, law, layout.gear_half_nodes[(gears[0].name, lab)],
                          layout.gear_half_nodes[(gears[1].name, lab)])


def drive_gains(train: GearTrain, layout: TrainLayout, drive_frequency: float = 20.0,
                drive_damping_ratio: float = 0.7) -> dict:
    """PD gains of the speed drive: natural frequency ``drive_frequency`` [Hz] with damping ratio
    ``drive_damping_ratio`` [-] on the train's polar inertia referred to the drive shaft.

    Returns ``k_p`` [N·m/rad], ``k_d`` [N·m·s/rad], ``J_drive_equivalent`` [kg·m²], ``J_polar`` and ``mass``
    (shaft → beams + gear halves) [kg·m², kg].
    """
    J_polar, mass = {}, {}
    for sh in train.shafts:
        z = layout.shaft_z[sh.name]
        secs = shaft_sections(train, sh.name, z)
        dz = np.diff(z)
        J_polar[sh.name] = float(sum(sp["inertia"][0, 0] * l for sp, l in zip(secs, dz)))
        mass[sh.name] = float(sum(sp["mass_per_length"] * l for sp, l in zip(secs, dz)))
    for (gname, lab), jp in layout.half_polar.items():
        J_polar[train.gear(gname).shaft] += jp
        mass[train.gear(gname).shaft] += layout.half_mass[(gname, lab)]
    J_sys = sum(J * layout.ratios[name] ** 2 for name, J in J_polar.items())
    wd = 2 * math.pi * drive_frequency
    k_p = J_sys * wd * wd
    k_d = 2 * drive_damping_ratio * math.sqrt(k_p * J_sys)
    return dict(k_p=k_p, k_d=k_d, J_drive_equivalent=J_sys, J_polar=J_polar, mass=mass)


def build_model(train: GearTrain, scenario: Scenario, housing=None, drive_frequency: float = 20.0,
                drive_damping_ratio: float = 0.7, show: bool = False, compiled: bool = True,
                housing_formulation: str = "linear", rotation_nodes: str = ROTATION_NODES[0]) -> Model:
    """Create the Exudyn system of ``train`` operated as ``scenario``.

    Parameters
    ----------
    train : the gear train
    scenario : speed, load and deviations
    housing : ``None`` (bearings to ground) or a reduced housing accepted by
        :func:`gearbox_mbs.mbs.housing.add_housing` (bearings to its seat markers)
    drive_frequency : natural frequency of the drive controller on the train inertia [Hz]
    drive_damping_ratio : damping ratio of the drive controller [-]
    show : create graphics (visualisation)
    compiled : evaluate the mesh elements with the numba kernel (same arithmetic as the numpy path)
    housing_formulation : 'linear' (fixed-base constant-matrix superelement, default) or 'ffrf'
        (Exudyn's floating-frame reduced-order body; same physics, slower)
    rotation_nodes : the shaft nodes' rotation coordinates: 'lie-group' (``NodeRigidBodyRotVecLG``, integrated on
        the rotation group: a spinning shaft's predictor is exact in the rotation, fewer Newton iterations) or
        'euler-parameters' (``NodeRigidBodyEP``); the force laws are written on Euler parameters and act on
        Lie-group nodes through :class:`gearbox_mbs.mbs.lie_group.LieGroupNodes`
    """
    import exudyn as exu
    import exudyn.itemInterface as eii
    from exudyn.rigidBodyUtilities import AngularVelocity2EulerParameters_t

    check_coast_friction(train, scenario)
    check_choice("rotation_nodes", rotation_nodes, ROTATION_NODES)
    lie = rotation_nodes == "lie-group"
    for m in train.meshes:
        if m.law != "sliced":
            raise ParameterError(f"mesh {m.name!r} law", m.law, "is available in the linear formulation only "
                                 "(formulation='linear'); the nonlinear model needs 'sliced'")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    layout = train_layout(train)
    ratios = layout.ratios
    om0 = scenario.drive_reference(0.0)[1]
    ground = mbs.AddObject(eii.ObjectGround(referencePosition=[0, 0, 0]))

    # ---------------- shafts
    shaft_nodes = {}
    for sh in train.shafts:
        z = layout.shaft_z[sh.name]
        x0, y0 = sh.axis_xy
        spin = [0, 0, ratios[sh.name] * om0]
        if lie:
            # body-frame angular velocity R_refᵀ ω: the spin about global z is about the beam axis, local x
            w_body = [spin[2], 0.0, 0.0]
            nodes = [mbs.AddNode(eii.NodeRigidBodyRotVecLG(
                referenceCoordinates=[x0, y0, float(zi)] + list(NU_REF_Z), initialVelocities=[0, 0, 0] + w_body,
                visualization=eii.VNodeRigidBodyRotVecLG(show=False))) for zi in z]
        else:
            ep_t = AngularVelocity2EulerParameters_t(spin, P_REF_Z)
            nodes = [mbs.AddNode(eii.NodeRigidBodyEP(
                referenceCoordinates=[x0, y0, float(zi)] + list(P_REF_Z), initialVelocities=[0, 0, 0] + list(ep_t),
                visualization=eii.VNodeRigidBodyEP(show=False))) for zi in z]
        sections = shaft_sections(train, sh.name, z)
        for e, sp in enumerate(sections):
            sec = exu.BeamSection()
            sec.stiffnessMatrix = sp["stiffness"]
            # Exudyn 1.13.6's beam ignores the section damping; β K is applied by ShaftDamping below (a zero
            # here keeps a later Exudyn that reads it from damping twice)
            sec.dampingMatrix = np.zeros((6, 6))
            sec.massPerLength = sp["mass_per_length"]
            sec.inertia = sp["inertia"]
            mbs.AddObject(eii.ObjectBeamGeometricallyExact(
                nodeNumbers=[nodes[e], nodes[e + 1]], length=float(z[e + 1] - z[e]), sectionData=sec,
                visualization=eii.VObjectBeamGeometricallyExact(show=show)))
        if sh.damping_beta > 0:
            law = ShaftDamping(z, sections, sh.damping_beta)
            _add_generic(mbs, eii, nodes, LieGroupNodes(law, len(nodes)) if lie else law)
        shaft_nodes[sh.name] = nodes

    # ---------------- gear halves (rigid bodies on the shaft node at the half centre)
    for key, (shaft, i) in layout.gear_half_nodes.items():
        mbs.AddObject(eii.ObjectRigidBody(nodeNumber=shaft_nodes[shaft][i], mass=layout.half_mass[key],
                                          inertia=[layout.half_polar[key], layout.half_diametral[key],
                                                   layout.half_diametral[key], 0, 0, 0],
                                          visualization=eii.VObjectRigidBody(show=False)))

    # ---------------- housing (optional) and bearings
    handles = None
    if housing is not None:

        handles = add_housing(mbs, housing, show=show, formulation=housing_formulation)
    bearing_objects = {}
    user_laws = []          # (law, [Exudyn nodes]) evaluated together in one generic element
    for b in train.bearings:
        sh = train.shaft(b.shaft)
        _, i = layout.bearing_node(train, b)
        node = shaft_nodes[b.shaft][i]
        m_node = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))
        pos = [sh.axis_xy[0], sh.axis_xy[1], float(layout.shaft_z[b.shaft][i])]
        offset = [0.0, 0.0, 0.0]
        if handles is not None:
            check_seat(b, handles.housing)
            m0 = handles.seat_markers[b.seat]
            # unloaded spring length = offset of the shaft node from the seat centre (the area-weighted
            # mean of the seat's interface nodes, where the seat marker sits)
            offset = [float(v) for v in np.asarray(pos) - handles.housing.interface_centres[b.seat]]
        else:
            m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=pos))
        k = [b.radial_stiffness, b.radial_stiffness, b.k_axial]
        c = [b.radial_damping, b.radial_damping, b.c_axial]
        bearing_objects[b.name] = mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m0, m_node], stiffness=k, damping=c, offset=offset, name=f"bearing:{b.name}",
            visualization=eii.VObjectConnectorCartesianSpringDamper(show=False)))
        if b.k_tilt > 0 or b.c_tilt > 0:
            user_laws.append((TiltSpring(P_REF_Z, b.k_tilt, b.c_tilt), [node]))

    # ---------------- meshes
    half_meshes, f_mesh = mesh_laws(train, scenario, layout, compiled)
    # the force the Newton residual is measured against (Lie-group nodes: a spinning shaft's predictor is exact
    # in the rotation, so the first residual of a step is small and an absolute tolerance decides)
    force_scale = max([abs(scenario.torque) / pair_geometry(train.gear_pair(m)).rb2 for m in train.meshes] + [1e3])
    if compiled and half_meshes:
        from gearbox_mbs.contact.mesh_kernel import announce_compile, mesh_eval

        announce_compile((mesh_eval,))
    for hm in half_meshes:
        user_laws.append((hm.law, [shaft_nodes[hm.node1[0]][hm.node1[1]], shaft_nodes[hm.node2[0]][hm.node2[1]]]))

    # ---------------- drive and load
    gains = drive_gains(train, layout, drive_frequency, drive_damping_ratio)
    drive_node = layout.drive_node(train)
    drive = SpeedDrive(P_REF_Z, scenario.drive_reference, gains["k_p"], gains["k_d"])
    user_laws.append((drive, [shaft_nodes[drive_node[0]][drive_node[1]]]))
    load_nodes, load_signs = layout.load_nodes(), layout.load_signs()
    for (ls, i_load), (_, _, share) in zip(load_nodes, layout.loads):
        sign = -math.copysign(1.0, ratios[ls])     # torque > 0 resists the rotation of that shaft, < 0 pushes it
        user_laws.append((AxialTorque(P_REF_Z, (lambda t, sh=share: sh * scenario.load_torque(t)), sign),
                          [shaft_nodes[ls][i_load]]))
    # one generic element for all user laws (meshes, drive, load, tilt springs)
    nodes_all = sorted({int(n) for _, ns in user_laws for n in ns})
    pos = {n: k for k, n in enumerate(nodes_all)}
    combined = CombinedLaw([(law, [pos[int(n)] for n in ns]) for law, ns in user_laws], len(nodes_all))
    obj = _add_generic(mbs, eii, nodes_all, LieGroupNodes(combined, len(nodes_all)) if lie else combined)
    for hm in half_meshes:
        hm.object_number = obj

    return Model(SC=SC, mbs=mbs, train=train, scenario=scenario, shaft_nodes=shaft_nodes, shaft_z=layout.shaft_z,
                 ratios=ratios, half_meshes=half_meshes, gear_half_nodes=layout.gear_half_nodes,
                 bearing_objects=bearing_objects, drive=drive, drive_node=drive_node,
                 load_nodes=load_nodes, load_signs=load_signs, mesh_frequency=f_mesh, housing=handles,
                 rotation_nodes=rotation_nodes,
                 info=dict(J_drive_equivalent=gains["J_drive_equivalent"], J_polar=gains["J_polar"],
                           mass=gains["mass"], drive_kp=gains["k_p"], drive_kd=gains["k_d"],
                           force_scale_n=force_scale,
                           n_nodes={k: len(v) for k, v in shaft_nodes.items()}))


def check_seat(bearing, housing):
    """A bearing's seat must be one of the reduced housing's seats."""
    if bearing.seat is None or bearing.seat not in housing.seat_names:
        raise ValueError(f"bearing {bearing.name!r}: seat {bearing.seat!r} not in housing seats "
                         f"{sorted(housing.seat_names)}")


def gear_eccentricity_deviations(train: GearTrain, eccentricity: dict, deviations: dict | None = None) -> dict:
    """Scenario deviations for the run-out of whole gears, entered consistently on every mesh of each gear.

    The core's eccentricity is a per-mesh, per-half deviation whose phase ψ is measured from that mesh's
    centre line e_c (driver axis → driven axis): E = e (cos(θ+ψ) e_c + sin(θ+ψ) e_z × e_c), θ the gear's
    global counter-clockwise shaft angle. One physical centre offset of a gear, E = e (cos(θ+ψ₀), sin(θ+ψ₀))
    in the global frame (ψ₀ from +x at θ = 0, as the lumped model's ``eccentricity_phase``), is therefore
    ψ = ψ₀ − angle(e_c) on each of its meshes, as 'pinion' where the gear drives and 'gear' where it is
    driven, on every half of the gear.

    Parameters
    ----------
    train : the gear train
    eccentricity : gear name → (e [m], ψ₀ [rad])
    deviations : existing scenario deviations (mesh name → tuple of HalfDeviation) to extend; not modified

    Returns
    -------
    dict mesh name → tuple of :class:`~gearbox_mbs.geometry.deviations.HalfDeviation`
    """

    names = {g.name for g in train.gears}
    for g in eccentricity:
        if g not in names:
            raise ValueError(f"eccentricity: gear {g!r} is not in the train (gears: {sorted(names)})")
    out = {k: tuple(v) for k, v in (deviations or {}).items()}
    for m in train.meshes:
        c1 = train.shaft(train.gear(m.pinion).shaft).axis_xy
        c2 = train.shaft(train.gear(m.gear).shaft).axis_xy
        angle_c = math.atan2(c2[1] - c1[1], c2[0] - c1[0])
        for role, gname in (("pinion", m.pinion), ("gear", m.gear)):
            if gname not in eccentricity:
                continue
            e, psi0 = eccentricity[gname]
            psi = (float(psi0) - angle_c + math.pi) % (2 * math.pi) - math.pi
            new = tuple(HalfDeviation(gear=role, half=label, eccentricity=float(e), eccentricity_phase=psi)
                        for label, _, _ in train.gear(gname).halves)
            out[m.name] = out.get(m.name, ()) + new
    return out


def _gap_function(devs, half: str, slices: HelixSlices, dphase: float, drive_sign: int):
    """Gap callable of one half-mesh for :class:`SlicedHalfMesh`: ``(φ1 [rad], φ2 [rad]) ->`` drive- and
    back-flank gaps and their angle derivatives [m, m/rad] from :func:`slice_gap_flanks`; the mesh phase is
    φ1 · ``dphase`` [cycles] (``dphase`` = drive_sign z1 / (2π) [cycles/rad]); ``gap.many`` takes arrays of
    angles (N,) (:data:`gearbox_mbs.contact.mesh_force.GapFn`), ``gap.coefficients`` is
    :func:`mounting_gap_coefficients` (None where the gap follows the mesh phase)."""

    def gap(phi1, phi2):
        return slice_gap_flanks(devs, half, slices, phi1 * dphase, phi1, phi2, drive_sign)

    coefficients = mounting_gap_coefficients(devs, half, slices, drive_sign)

    def many(phi1, phi2):
        if coefficients is not None:
            return gaps_from_coefficients(coefficients, phi1, phi2)
        phi1 = np.asarray(phi1, float)
        return slice_gap_flanks_many(devs, half, slices, phi1 * dphase, phi1, phi2, drive_sign)
    gap.many = many
    gap.coefficients = coefficients
    return gap


def _add_generic(mbs, eii, nodes, law) -> int:
    """Add an ``ObjectGenericODE2`` on ``nodes`` whose force and Jacobian come from ``law``."""

    def uf_force(mbs_, t, item, q, q_t):
        return law.force(t, np.asarray(q), np.asarray(q_t))

    def uf_jac(mbs_, t, item, q, q_t, f_q, f_qt):
        return law.jacobian(t, np.asarray(q), np.asarray(q_t), f_q, f_qt)

    return mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=list(nodes),
                                               forceUserFunction=uf_force, jacobianUserFunction=uf_jac,
                                               visualization=eii.VObjectGenericODE2(show=False)))
