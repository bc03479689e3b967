"""Parameters of a general parallel-axis gear train: shafts, gears on shafts, bearings, meshes (SI).

All shaft axes are parallel to the global z axis; a shaft is placed by the (x, y) of its axis.
Every class is a frozen dataclass validated on construction (:class:`~gearbox_mbs.errors.ParameterError`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real, ParameterError
from gearbox_mbs.inputs.gears import check_name, GearPair, HelicalGear, HerringboneGear
from gearbox_mbs.inputs.material import Material


@dataclass(frozen=True)
class ShaftSegment:
    """A cylindrical (optionally hollow) shaft segment from ``z_start`` to ``z_end``.

    Parameters
    ----------
    z_start, z_end : axial limits [m], z_start < z_end
    outer_diameter : [m] > 0
    inner_diameter : bore [m], 0 ≤ d_i < d_o
    """

    z_start: float
    z_end: float
    outer_diameter: float
    inner_diameter: float = 0.0

    def __post_init__(self):
        check_real("z_start", self.z_start, -100.0, 100.0, unit="m")
        check_real("z_end", self.z_end, self.z_start, 100.0, lo_open=True, unit="m")
        check_real("outer_diameter", self.outer_diameter, 0.0, 20.0, lo_open=True, unit="m")
        check_real("inner_diameter", self.inner_diameter, 0.0, self.outer_diameter, hi_open=True, unit="m")


@dataclass(frozen=True)
class Shaft:
    """A stepped shaft discretised by geometrically exact beam elements.

    Parameters
    ----------
    name : label (e.g. ``input``)
    axis_xy : (x, y) of the shaft axis [m]
    segments : contiguous :class:`ShaftSegment` s in increasing z
    material : shaft material
    n_elements : number of beam elements [-] (seed 002: 100 input, 106 output)
    damping_beta : stiffness-proportional material damping β [s] (sectional damping = β · stiffness;
        modal damping ratio ζ = β ω / 2)
    shear_coefficient : Timoshenko shear coefficient κ [-]; ``None`` = 6(1+ν)/(7+6ν) (solid circle)
    """

    name: str
    axis_xy: tuple[float, float]
    segments: tuple[ShaftSegment, ...]
    material: Material = field(default_factory=Material)
    n_elements: int = 40
    damping_beta: float = 5e-6
    shear_coefficient: float | None = None

    def __post_init__(self):
        check_name("name", self.name)
        if len(self.axis_xy) != 2:
            raise ParameterError("axis_xy", self.axis_xy, "must be (x, y) in m")
        for i, v in enumerate(self.axis_xy):
            check_real(f"axis_xy[{i}]", v, -100.0, 100.0, unit="m")
        if not self.segments:
            raise ParameterError("segments", self.segments, "must hold at least one ShaftSegment")
        segs = tuple(self.segments)
        object.__setattr__(self, "segments", segs)
        for i in range(1, len(segs)):
            if abs(segs[i].z_start - segs[i - 1].z_end) > 1e-9:
                raise ParameterError(f"segments[{i}].z_start", segs[i].z_start,
                                     f"must equal segments[{i - 1}].z_end = {segs[i - 1].z_end} (contiguous)")
        check_int("n_elements", self.n_elements, 1, 5000)
        check_real("damping_beta", self.damping_beta, 0.0, 1.0, unit="s")
        if self.shear_coefficient is not None:
            check_real("shear_coefficient", self.shear_coefficient, 0.0, 1.0, lo_open=True)

    @property
    def z_start(self) -> float:
        return self.segments[0].z_start

    @property
    def z_end(self) -> float:
        return self.segments[-1].z_end

    @property
    def length(self) -> float:
        return self.z_end - self.z_start

    def segment_at(self, z: float) -> ShaftSegment:
        """The segment containing axial position ``z`` [m]."""
        for s in self.segments:
            if s.z_start - 1e-12 <= z <= s.z_end + 1e-12:
                return s
        raise ParameterError("z", z, f"must lie on shaft {self.name!r} [{self.z_start}, {self.z_end}] m")

    def with_(self, **changes) -> "Shaft":
        return replace(self, **changes)


ATTACHMENTS = ("node", "face")
#: factor on the section stiffness of the shaft elements under a face-attached half (RBE2 penalty) [-]: the
#: static compliance left in the tie is ≈ 1/factor of that of the bare shaft under the face
#: (validation/gear_attachment.md: GMF force within 0.1 % of factor 10⁴)
FACE_TIE_FACTOR = 1000.0


@dataclass(frozen=True)
class GearOnShaft:
    """A (herringbone or helical) gear rigidly attached to a shaft.

    Parameters
    ----------
    name : label (e.g. ``pinion``)
    shaft : name of the carrying shaft
    gear : :class:`HelicalGear` or :class:`HerringboneGear`
    z : axial position of the gear centre (mid-plane of the gap for a herringbone gear) [m]
    mass, polar_inertia, diametral_inertia : the gear body given directly (all three or none) — mass [kg],
        inertia about the axis and about a diameter through the gear centre [kg·m²]; ``None`` = an annulus of
        the gear material from the shaft to the reference diameter. A herringbone gear's halves each carry
        half the mass and polar inertia and the diametral inertia that sums to the given one about the centre.
    attachment : how each half grips its shaft — 'node' (the half is a rigid body on the one shaft node at its
        centre; the shaft under the teeth bends and twists with its own section) or 'face' (RBE2-like: the
        shaft under the half's face width moves rigidly with the half — its elements get
        :data:`FACE_TIE_FACTOR` × their section stiffness, a penalty tie in both formulations)
    hub_diameter : outer diameter [m] of the gear body that joins the shaft over the whole gear (under both
        faces and across the gap between the halves of a herringbone gear: the hub connection between the
        halves), acting with the shaft as one section (stiffness of the full section; the material outside the
        shaft adds mass only in the gap, the halves already hold it under the faces); ``None`` = the halves
        are joined through the shaft alone. E.g. an integral pinion shaft: the root diameter.
    """

    name: str
    shaft: str
    gear: HelicalGear | HerringboneGear
    z: float = 0.0
    mass: float | None = None
    polar_inertia: float | None = None
    diametral_inertia: float | None = None
    attachment: str = "node"
    hub_diameter: float | None = None

    def __post_init__(self):
        check_name("name", self.name)
        check_name("shaft", self.shaft)
        if not isinstance(self.gear, (HelicalGear, HerringboneGear)):
            raise ParameterError("gear", type(self.gear).__name__, "must be a HelicalGear or HerringboneGear")
        check_real("z", self.z, -100.0, 100.0, unit="m")
        check_choice("attachment", self.attachment, ATTACHMENTS)
        if self.hub_diameter is not None:
            check_real("hub_diameter", self.hub_diameter, 0.0, 20.0, lo_open=True, unit="m")
        given = [v is not None for v in (self.mass, self.polar_inertia, self.diametral_inertia)]
        if any(given) and not all(given):
            raise ParameterError("mass", (self.mass, self.polar_inertia, self.diametral_inertia),
                                 "mass, polar_inertia and diametral_inertia must be given together (or none)")
        if all(given):
            check_real("mass", self.mass, 0.0, 1e7, lo_open=True, unit="kg")
            check_real("polar_inertia", self.polar_inertia, 0.0, 1e7, lo_open=True, unit="kg·m²")
            check_real("diametral_inertia", self.diametral_inertia, 0.0, 1e7, lo_open=True, unit="kg·m²")
            if self.polar_inertia > 2.0 * self.diametral_inertia * (1 + 1e-12):
                raise ParameterError("polar_inertia", self.polar_inertia,
                                     f"must be ≤ 2 × diametral_inertia = {2 * self.diametral_inertia:g} kg·m² "
                                     "(no rigid body has I_p > 2 I_d)")
            if isinstance(self.gear, HerringboneGear):
                o = 0.5 * (self.gear.half_offsets[1] - self.gear.half_offsets[0])
                if self.diametral_inertia <= self.mass * o * o:
                    raise ParameterError("diametral_inertia", self.diametral_inertia,
                                         f"must exceed mass × (half offset)² = {self.mass * o * o:g} kg·m² "
                                         "(the two halves alone have that much)")

    @property
    def body_given(self) -> bool:
        """Mass and inertia given directly (not derived from the tooth geometry)."""
        return self.mass is not None

    def half_inertia(self) -> tuple[float, float, float]:
        """Mass [kg], polar and diametral inertia about its own centre [kg·m²] of each half of a gear body
        given directly (one half for a helical gear: the whole body)."""
        n = len(self.halves)
        if n == 1:
            return self.mass, self.polar_inertia, self.diametral_inertia
        o = 0.5 * (self.gear.half_offsets[1] - self.gear.half_offsets[0])
        m = self.mass / 2
        return m, self.polar_inertia / 2, self.diametral_inertia / 2 - m * o * o

    @property
    def halves(self) -> tuple[tuple[str, HelicalGear, float], ...]:
        """(label, helical half, axial centre [m]): ('L', …), ('R', …) for herringbone, ('L', …) alone for helical."""
        g = self.gear
        if isinstance(g, HerringboneGear):
            left, right = g.halves
            oL, oR = g.half_offsets
            return (("L", left, self.z + oL), ("R", right, self.z + oR))
        return (("L", g, self.z),)

    @property
    def extent(self) -> tuple[float, float]:
        """Axial extent of the toothed body (first to last face edge) [m]."""
        zs = [(zc - 0.5 * h.face_width, zc + 0.5 * h.face_width) for _, h, zc in self.halves]
        return min(a for a, _ in zs), max(b for _, b in zs)


BEARING_KINDS = ("fixed", "floating")


@dataclass(frozen=True)
class Bearing:
    """A rolling bearing as a linear spring-damper between a shaft node and the housing (or ground).

    Parameters
    ----------
    name : label (e.g. ``input-fixed``)
    shaft : name of the shaft
    z : axial position [m]
    radial_stiffness, axial_stiffness : [N/m]
    tilt_stiffness : [N·m/rad]
    radial_damping, axial_damping : [N·s/m]; tilt_damping : [N·m·s/rad]
    kind : 'fixed' (carries axial load) or 'floating' (axial stiffness and damping ignored)
    self_aligning : True (spherical roller bearing): tilt stiffness and damping ignored
    seat : housing seat name this bearing sits in (e.g. ``seat-input-fixed``); ``None`` = ground only
    """

    name: str
    shaft: str
    z: float
    radial_stiffness: float
    axial_stiffness: float = 0.0
    tilt_stiffness: float = 0.0
    radial_damping: float = 0.0
    axial_damping: float = 0.0
    tilt_damping: float = 0.0
    kind: str = "floating"
    self_aligning: bool = True
    seat: str | None = None

    def __post_init__(self):
        check_name("name", self.name)
        check_name("shaft", self.shaft)
        check_real("z", self.z, -100.0, 100.0, unit="m")
        check_real("radial_stiffness", self.radial_stiffness, 0.0, 1e14, lo_open=True, unit="N/m")
        check_real("axial_stiffness", self.axial_stiffness, 0.0, 1e14, unit="N/m")
        check_real("tilt_stiffness", self.tilt_stiffness, 0.0, 1e14, unit="N·m/rad")
        check_real("radial_damping", self.radial_damping, 0.0, 1e12, unit="N·s/m")
        check_real("axial_damping", self.axial_damping, 0.0, 1e12, unit="N·s/m")
        check_real("tilt_damping", self.tilt_damping, 0.0, 1e12, unit="N·m·s/rad")
        check_choice("kind", self.kind, BEARING_KINDS)
        check_bool("self_aligning", self.self_aligning)
        if self.kind == "fixed" and self.axial_stiffness <= 0:
            raise ParameterError("axial_stiffness", self.axial_stiffness, "must be > 0 N/m for a 'fixed' bearing")
        if self.seat is not None:
            check_name("seat", self.seat)

    @property
    def k_axial(self) -> float:
        """Effective axial stiffness [N/m] (0 for a floating bearing)."""
        return self.axial_stiffness if self.kind == "fixed" else 0.0

    @property
    def c_axial(self) -> float:
        return self.axial_damping if self.kind == "fixed" else 0.0

    @property
    def k_tilt(self) -> float:
        """Effective tilt stiffness [N·m/rad] (0 for a self-aligning bearing)."""
        return 0.0 if self.self_aligning else self.tilt_stiffness

    @property
    def c_tilt(self) -> float:
        return 0.0 if self.self_aligning else self.tilt_damping


STIFFNESS_SHAPES = ("smooth", "constant", "mean")
MESH_LAWS = ("sliced", "linear")
CONTACT_POINTS = ("pitch", "load")


@dataclass(frozen=True)
class Mesh:
    """A gear mesh between two gears of the train (gear 1 = pinion = the driving side).

    Parameters
    ----------
    name : label used in channel names (e.g. ``pinion-gear``)
    pinion, gear : names of the two :class:`GearOnShaft`
    slices_per_half : number of slices S per helix half [-]
    damping_ratio : mesh damping ratio ζ [-] (per half along the tooth normal c_n = 2 ζ √(k_mean m_eq) / cos β_b,
        m_eq the reduced mass of the two halves on the transverse line of action)
    friction : Coulomb friction coefficient μ [-] (seed 002: 0.15)
    stagger : herringbone stagger of the right half relative to the left [mesh cycles]
    backlash : circumferential backlash j_t at the working pitch circle [m]
    stiffness_shape : 'smooth' or 'constant' single-pair shape (slices), or 'mean' (constant
        k_mean = c_γα b / cos²β_b per half, the ISO mean stiffness along the tooth normal)
    stiffness_scale : factor on the ISO 6336-1 mean stiffness k_mean [-]
    friction_smoothing : length s_ε over which the friction sign changes at the pitch point [m]
    law : 'sliced' (the sliced helical contact: both flanks, backlash, deviations, friction) or 'linear'
        (a bilateral linear spring of stiffness ``linear_stiffness`` or ``stiffness_table`` along the one
        transverse line of action of a spur pair, damping c = 2 ζ √(k m_eq) following k; the linear
        rotordynamic mesh, e.g. ROSS's; linear formulation only; slices, backlash, stagger, stiffness
        shape and scale are not used)
    linear_stiffness : constant stiffness of the 'linear' law [N/m]
    stiffness_table : stiffness of the 'linear' law [N/m] at N equally spaced mesh phases i/N of the nominal
        pinion angle over one mesh cycle (i = 0 … N−1, from φ₁ = 0; periodic, linearly interpolated)
    contact_point : where each slice's drive-flank normal force acts on the transverse line of action — 'pitch'
        (the pitch point) or 'load' (the load-weighted position of the teeth in contact in that slice, weights
        their single-pair stiffness shares; the tilting moments follow it); 'sliced' law only
    """

    name: str
    pinion: str
    gear: str
    slices_per_half: int = 20
    damping_ratio: float = 0.05
    friction: float = 0.0
    stagger: float = 0.0
    backlash: float = 0.0005
    stiffness_shape: str = "smooth"
    stiffness_scale: float = 1.0
    friction_smoothing: float = 5e-4
    law: str = "sliced"
    linear_stiffness: float | None = None
    stiffness_table: tuple | None = None
    contact_point: str = "pitch"

    def __post_init__(self):
        check_name("name", self.name)
        check_name("pinion", self.pinion)
        check_choice("contact_point", self.contact_point, CONTACT_POINTS)
        check_name("gear", self.gear)
        if self.pinion == self.gear:
            raise ParameterError("gear", self.gear, "must differ from the pinion")
        check_int("slices_per_half", self.slices_per_half, 1, 500)
        check_real("damping_ratio", self.damping_ratio, 0.0, 1.0, unit="-")
        check_real("friction", self.friction, 0.0, 1.0, unit="-")
        check_real("stagger", self.stagger, -1.0, 1.0, unit="cycles")
        check_real("backlash", self.backlash, 0.0, 0.05, unit="m")
        check_choice("stiffness_shape", self.stiffness_shape, STIFFNESS_SHAPES)
        check_real("stiffness_scale", self.stiffness_scale, 0.0, 1e6, lo_open=True)
        check_real("friction_smoothing", self.friction_smoothing, 0.0, 0.1, lo_open=True, unit="m")
        check_choice("law", self.law, MESH_LAWS)
        if self.linear_stiffness is not None:
            check_real("linear_stiffness", self.linear_stiffness, 0.0, 1e14, lo_open=True, unit="N/m")
        if self.stiffness_table is not None:
            try:
                table = tuple(float(v) for v in self.stiffness_table)
            except (TypeError, ValueError):
                raise ParameterError("stiffness_table", self.stiffness_table,
                                     "must be a sequence of stiffnesses in N/m") from None
            if len(table) < 2:
                raise ParameterError("stiffness_table", self.stiffness_table, "must hold at least 2 values (N/m)")
            for i, v in enumerate(table):
                check_real(f"stiffness_table[{i}]", v, 0.0, 1e14, lo_open=True, unit="N/m")
            object.__setattr__(self, "stiffness_table", table)
        if self.law == "linear":
            if (self.linear_stiffness is None) == (self.stiffness_table is None):
                raise ParameterError("linear_stiffness", self.linear_stiffness,
                                     "the 'linear' mesh law needs exactly one of linear_stiffness (N/m) or stiffness_table")
            if self.friction != 0.0:
                raise ParameterError("friction", self.friction, "must be 0 with the 'linear' mesh law (no friction model)")
        elif self.linear_stiffness is not None or self.stiffness_table is not None:
            raise ParameterError("law", self.law, "must be 'linear' when linear_stiffness or stiffness_table is given")


@dataclass(frozen=True)
class GearTrain:
    """A parallel-axis gear train.

    Parameters
    ----------
    name : label
    shafts, gears, bearings, meshes : tuples of :class:`Shaft`, :class:`GearOnShaft`, :class:`Bearing`,
        :class:`Mesh`
    drive_shaft : shaft whose speed is controlled (input) [name]
    load_shaft : shaft carrying the output torque [name], or a tuple of names (power split: the scenario
        torque is divided by ``load_shares``)
    drive_z, load_z : axial positions of the coupling (drive / load application) [m]; ``None`` = the
        shaft end farther from the gears; ``load_z`` may be a tuple (one per load shaft)
    load_shares : fractions of the scenario torque on each load shaft [-] (sum 1); ``None`` = equal
    """

    name: str
    shafts: tuple[Shaft, ...]
    gears: tuple[GearOnShaft, ...]
    bearings: tuple[Bearing, ...]
    meshes: tuple[Mesh, ...]
    drive_shaft: str
    load_shaft: str
    drive_z: float | None = None
    load_z: float | tuple | None = None
    load_shares: tuple | None = None

    def __post_init__(self):
        check_name("name", self.name)
        for attr in ("shafts", "gears", "bearings", "meshes"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        for attr, items in (("shafts", self.shafts), ("gears", self.gears), ("bearings", self.bearings),
                            ("meshes", self.meshes)):
            names = [it.name for it in items]
            if len(set(names)) != len(names):
                raise ParameterError(attr, names, "names must be unique")
        shafts = {s.name: s for s in self.shafts}
        for g in self.gears:
            if g.shaft not in shafts:
                raise ParameterError(f"gears[{g.name}].shaft", g.shaft, f"must be one of {sorted(shafts)}")
            sh = shafts[g.shaft]
            for _, half, zc in g.halves:
                for zz in (zc - 0.5 * half.face_width, zc + 0.5 * half.face_width):
                    sh.segment_at(zz)
        for b in self.bearings:
            if b.shaft not in shafts:
                raise ParameterError(f"bearings[{b.name}].shaft", b.shaft, f"must be one of {sorted(shafts)}")
            shafts[b.shaft].segment_at(b.z)
        gears = {g.name: g for g in self.gears}
        for m in self.meshes:
            for role in ("pinion", "gear"):
                if getattr(m, role) not in gears:
                    raise ParameterError(f"meshes[{m.name}].{role}", getattr(m, role), f"must be one of {sorted(gears)}")
            self.gear_pair(m)  # validates that the two gears can mesh at the shafts' distance
            if m.law == "linear":
                for role in ("pinion", "gear"):
                    g = gears[getattr(m, role)].gear
                    if isinstance(g, HerringboneGear) or g.helix_angle != 0.0:
                        raise ParameterError(f"meshes[{m.name}].law", m.law,
                                             f"'linear' needs spur gears (helix angle 0); {role} "
                                             f"{getattr(m, role)!r} is not one")
        if self.drive_shaft not in shafts:
            raise ParameterError("drive_shaft", self.drive_shaft, f"must be one of {sorted(shafts)}")
        for ls in self.load_shafts:
            if ls not in shafts:
                raise ParameterError("load_shaft", ls, f"must be one of {sorted(shafts)}")
        if self.drive_z is not None:
            shafts[self.drive_shaft].segment_at(check_real("drive_z", self.drive_z, -100.0, 100.0, unit="m"))
        lz = self.load_positions
        if len(lz) != len(self.load_shafts):
            raise ParameterError("load_z", self.load_z, f"must give one position per load shaft ({len(self.load_shafts)})")
        for ls, z in zip(self.load_shafts, lz):
            if z is not None:
                shafts[ls].segment_at(check_real("load_z", z, -100.0, 100.0, unit="m"))
        sh = self.shares
        if len(sh) != len(self.load_shafts) or any(v < 0 for v in sh) or abs(sum(sh) - 1.0) > 1e-9:
            raise ParameterError("load_shares", self.load_shares, "must be non-negative fractions, one per load shaft, sum 1")

    @property
    def load_shafts(self) -> tuple[str, ...]:
        """Names of the load shafts."""
        return (self.load_shaft,) if isinstance(self.load_shaft, str) else tuple(self.load_shaft)

    @property
    def load_positions(self) -> tuple:
        """Load positions per load shaft [m] (``None`` = far end)."""
        if isinstance(self.load_z, (tuple, list)):
            return tuple(self.load_z)
        return (self.load_z,) * len(self.load_shafts)

    @property
    def shares(self) -> tuple[float, ...]:
        """Torque fractions per load shaft [-]."""
        n = len(self.load_shafts)
        return tuple(float(v) for v in self.load_shares) if self.load_shares is not None else (1.0 / n,) * n

    def shaft(self, name: str) -> Shaft:
        for s in self.shafts:
            if s.name == name:
                return s
        raise ParameterError("shaft", name, f"must be one of {[s.name for s in self.shafts]}")

    def gear(self, name: str) -> GearOnShaft:
        for g in self.gears:
            if g.name == name:
                return g
        raise ParameterError("gear", name, f"must be one of {[g.name for g in self.gears]}")

    def gear_pair(self, mesh: Mesh) -> GearPair:
        """The :class:`GearPair` that ``mesh`` is built on, at the centre distance of the two shaft axes."""
        g1, g2 = self.gear(mesh.pinion), self.gear(mesh.gear)
        s1, s2 = self.shaft(g1.shaft), self.shaft(g2.shaft)
        a = math.hypot(s2.axis_xy[0] - s1.axis_xy[0], s2.axis_xy[1] - s1.axis_xy[1])
        return GearPair(pinion=g1.gear, gear=g2.gear, center_distance=a, backlash=mesh.backlash, name=mesh.name)

    def with_(self, **changes) -> "GearTrain":
        return replace(self, **changes)

    def replace_item(self, collection: str, name: str, **changes) -> "GearTrain":
        """A copy with item ``name`` of ``collection`` ('shafts', 'gears', 'bearings', 'meshes') changed."""
        items = tuple(replace(it, **changes) if it.name == name else it for it in getattr(self, collection))
        if all(it.name != name for it in items):
            raise ParameterError(collection, name, f"no item named {name!r}")
        return replace(self, **{collection: items})
