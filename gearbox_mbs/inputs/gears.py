"""Gear parameters as frozen, validated dataclasses (SI units, angles in rad).

A herringbone (double-helical) gear is two helical halves of opposite hand separated by a gap
(groove). The *left* half is the one at negative axial position z (z = shaft axis).

Every wrong value raises :class:`~gearbox_mbs.errors.ParameterError` (a ``ValueError``) naming the field,
the value and the valid range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real, ParameterError
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.inputs.material import Material

#: ISO 53 basic racks: name → (addendum h_aP/m_n, dedendum h_fP/m_n, root radius ρ_fP/m_n).
ISO53_RACKS: dict[str, tuple[float, float, float]] = {
    "A": (1.0, 1.25, 0.38),
    "B": (1.0, 1.25, 0.30),
    "C": (1.0, 1.25, 0.25),
    "D": (1.0, 1.40, 0.39),
}


def check_name(field_name: str, name) -> str:
    """``name`` if it is a label usable in channel names (non-empty, no spaces, '.' or '/'), else
    :class:`ParameterError` naming ``field_name``."""
    if not isinstance(name, str) or not name or any(c in name for c in " ./"):
        raise ParameterError(field_name, name, "must be a non-empty string without spaces, '.' or '/'")
    return name


def _check_common(obj, *, allow_spur: bool = True) -> None:
    object.__setattr__(obj, "teeth", check_int("teeth", obj.teeth, 5, 2000))
    check_real("normal_module", obj.normal_module, 1e-4, 0.2, unit="m")
    if allow_spur:
        check_real("helix_angle", obj.helix_angle, 0.0, math.radians(45.0), hi_open=True, unit="rad")
    else:
        check_real("helix_angle", obj.helix_angle, 0.0, math.radians(45.0), lo_open=True, hi_open=True,
                   unit="rad (0° < β < 45°)")
    check_real("normal_pressure_angle", obj.normal_pressure_angle, math.radians(10.0), math.radians(35.0),
               unit="rad (10°…35°)")
    check_real("face_width", obj.face_width, 1e-4, 5.0, lo_open=True, unit="m")
    check_real("profile_shift", obj.profile_shift, -1.5, 2.0)
    check_real("addendum_coef", obj.addendum_coef, 0.5, 1.5)
    check_real("dedendum_coef", obj.dedendum_coef, 0.8, 2.0)
    if obj.dedendum_coef <= obj.addendum_coef:
        raise ParameterError("dedendum_coef", obj.dedendum_coef,
                             f"must exceed addendum_coef = {obj.addendum_coef} (tip clearance)")
    check_real("root_radius_coef", obj.root_radius_coef, 0.0, 0.6)
    check_real("bore_diameter", obj.bore_diameter, 0.0, 10.0, unit="m")
    if not isinstance(obj.material, Material):
        raise ParameterError("material", obj.material, "must be a Material")
    check_bool("internal", obj.internal)
    d = obj.teeth * obj.normal_module / math.cos(obj.helix_angle)
    d_root = d - 2.0 * obj.normal_module * (obj.dedendum_coef - obj.profile_shift)
    if not obj.internal and obj.bore_diameter >= 0.9 * d_root:
        raise ParameterError("bore_diameter", obj.bore_diameter,
                             f"must be below 0.9 × root diameter = {0.9 * d_root:.6g} m")


@dataclass(frozen=True)
class HelicalGear:
    """One helical gear (or one helix half of a herringbone gear).

    Parameters
    ----------
    teeth : number of teeth z [-] (positive also for internal gears)
    normal_module : normal module m_n [m]
    helix_angle : reference helix angle β [rad], 0 ≤ β < 45° (0 = spur)
    hand : +1 right-hand, −1 left-hand helix [-]
    normal_pressure_angle : α_n [rad]
    face_width : face width b of this helix [m]
    profile_shift : profile shift coefficient x [-] (ISO 21771 sign convention)
    addendum_coef, dedendum_coef, root_radius_coef : basic rack h_aP/m_n, h_fP/m_n, ρ_fP/m_n [-]
    bore_diameter : bore of the gear body [m] (0 = solid)
    material : :class:`Material`
    internal : True for an internal (ring) gear
    """

    teeth: int
    normal_module: float
    helix_angle: float
    hand: int = 1
    normal_pressure_angle: float = math.radians(20.0)
    face_width: float = 0.05
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25
    root_radius_coef: float = 0.38
    bore_diameter: float = 0.0
    material: Material = field(default_factory=Material)
    internal: bool = False

    def __post_init__(self):
        _check_common(self, allow_spur=True)
        check_choice("hand", self.hand, (1, -1))


@dataclass(frozen=True)
class HerringboneGear:
    """A herringbone gear: two helical halves of opposite hand and equal face width with a gap between.

    Parameters
    ----------
    teeth, normal_module, normal_pressure_angle, profile_shift, addendum_coef, dedendum_coef,
    root_radius_coef, bore_diameter, material, internal : as :class:`HelicalGear`
    helix_angle : β of both halves [rad], 0° < β < 45°
    face_width : face width of *one* helix [m]
    gap_width : axial width of the gap (relief groove) between the helices [m]
    hand_left : hand of the left half (at negative z) [-]; the right half has the opposite hand
    """

    teeth: int
    normal_module: float
    helix_angle: float
    face_width: float
    gap_width: float = 0.0
    hand_left: int = 1
    normal_pressure_angle: float = math.radians(20.0)
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25
    root_radius_coef: float = 0.38
    bore_diameter: float = 0.0
    material: Material = field(default_factory=Material)
    internal: bool = False

    def __post_init__(self):
        _check_common(self, allow_spur=False)
        check_real("gap_width", self.gap_width, 0.0, 5.0, unit="m")
        check_choice("hand_left", self.hand_left, (1, -1))

    @property
    def total_width(self) -> float:
        """Overall axial width 2 b + gap [m]."""
        return 2.0 * self.face_width + self.gap_width

    @property
    def half_offsets(self) -> tuple[float, float]:
        """Axial positions of the left and right half centres relative to the gear centre [m]."""
        s = 0.5 * (self.face_width + self.gap_width)
        return (-s, s)

    @property
    def halves(self) -> tuple[HelicalGear, HelicalGear]:
        """(left, right) helical halves."""
        kw = {f.name: getattr(self, f.name) for f in fields(HelicalGear) if f.name != "hand"}
        return HelicalGear(hand=self.hand_left, **kw), HelicalGear(hand=-self.hand_left, **kw)


Gear = HelicalGear | HerringboneGear


def as_helical(gear: Gear) -> HelicalGear:
    """The helical gear that stands for one half of ``gear`` (its left half for a herringbone gear)."""
    return gear.halves[0] if isinstance(gear, HerringboneGear) else gear


@dataclass(frozen=True)
class GearPair:
    """A gear mesh between a pinion (or planet) and a gear (or ring, ``internal=True``).

    Parameters
    ----------
    pinion, gear : :class:`HelicalGear` or :class:`HerringboneGear` (both of the same kind)
    center_distance : operating centre distance a_w [m]; ``None`` = the zero-backlash distance for
        the given profile shifts
    backlash : circumferential (transverse) backlash j_t at the working pitch circle [m], ≥ 0
    name : label used in result channel names (e.g. ``pinion-gear``)
    """

    pinion: Gear
    gear: Gear
    center_distance: float | None = None
    backlash: float = 0.0
    name: str = "pinion-gear"

    def __post_init__(self):
        p, g = self.pinion, self.gear
        if type(p) is not type(g):
            raise ParameterError("gear", type(g).__name__, f"must be of the same kind as the pinion ({type(p).__name__})")
        if p.internal:
            raise ParameterError("pinion.internal", True, "the pinion (planet) must be an external gear")
        for attr, tol in (("normal_module", 1e-12), ("helix_angle", 1e-12), ("normal_pressure_angle", 1e-12)):
            if abs(getattr(p, attr) - getattr(g, attr)) > tol:
                raise ParameterError(f"gear.{attr}", getattr(g, attr),
                                     f"must equal the pinion's {attr} = {getattr(p, attr)!r} to mesh")
        hp = p.hand if isinstance(p, HelicalGear) else p.hand_left
        hg = g.hand if isinstance(g, HelicalGear) else g.hand_left
        if p.helix_angle > 0:
            need = hp if g.internal else -hp
            if hg != need:
                raise ParameterError("gear.hand" if isinstance(g, HelicalGear) else "gear.hand_left", hg,
                                     f"must be {need} ({'same' if g.internal else 'opposite'} hand to the pinion "
                                     f"for an {'internal' if g.internal else 'external'} mesh)")
        if g.internal and g.teeth - p.teeth < 10:
            raise ParameterError("gear.teeth", g.teeth,
                                 f"an internal gear needs at least 10 more teeth than the pinion ({p.teeth})")
        check_real("backlash", self.backlash, 0.0, 0.05, unit="m")
        if self.center_distance is not None:
            check_real("center_distance", self.center_distance, 0.0, 50.0, lo_open=True, unit="m")
        check_name("name", self.name)
        # geometric feasibility (cannot mesh, contact ratio, undercut, tip thickness) is checked here
        pair_geometry(self)

    @property
    def internal(self) -> bool:
        """True for an internal (ring) mesh."""
        return self.gear.internal

    @property
    def is_herringbone(self) -> bool:
        return isinstance(self.pinion, HerringboneGear)

    @property
    def mesh_face_width(self) -> float:
        """Common face width of one helix [m]."""
        return min(self.pinion.face_width, self.gear.face_width)

    def with_(self, **changes) -> "GearPair":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)
