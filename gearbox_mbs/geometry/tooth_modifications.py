"""Tooth micro-geometry of one flank as a gap along the transverse line of action (pure numpy).

Convention. Every amount is measured in the transverse section along the base tangent (the transverse
line of action), as ISO 21771 gives flank modifications and gear measuring machines report profile and
helix deviations. A spring along the 3-D tooth normal sees cos β_b times this value. Positive gap =
material removed from the flank = less compression. The drive flank is meant (the pinion drives).

Coordinates. A point of a flank is located by its *roll length* ρ [m], the distance from the base
circle along the generating line (ρ = r_b ξ with the roll angle ξ [rad]; diameter d = 2 √(r_b² + ρ²)),
and by ζ [m], the axial position from the centre of the helix half (the ζ of
:class:`~gearbox_mbs.geometry.slices.HelixSlices`). On the path of contact a tooth pair at roll position
u [base pitches from the start of contact A] touches the pinion at ρ1 = T1A + u p_bt and the gear at
ρ2 = a sin α_wt ∓ ρ1 (− external, + internal). The pinion tip is at u = ε_α, its start of active profile
(SAP) at u = 0; for the gear it is the other way round.

Modifications of one flank (:class:`FlankModification`), ρ_tip/ρ_SAP the ends of the active profile,
ρ_m their middle, L_α = ρ_tip − ρ_SAP (signed):

* tip relief      C_a max(t, 0)^p,   t = (ρ − ρ_s)/(ρ_tip − ρ_s)   (p = 1 linear, 2 parabolic)
* root relief     C_f max(t, 0)^p,   t = (ρ − ρ_s)/(ρ_SAP − ρ_s)
  (start ρ_s from a diameter or a roll angle; default: the boundary of single-pair contact, i.e. "long"
  relief over the whole double-contact zone: u = 1 for the pinion tip, ε_α − 1 for its root, the other
  way round for the gear)
* profile crowning C_α (2 (ρ − ρ_m)/L_α)²  (C_α at both ends of the active profile)
* profile slope    f_Hα (ρ − ρ_m)/L_α     (tip relieved by f_Hα/2; as ``HalfDeviation.profile_slope``)
* lead crowning    C_β (2ζ/b)²            (as ``HalfDeviation.crowning``, but transverse)
* helix slope      f_Hβ ζ/b               (+f_Hβ/2 at ζ = +b/2; as ``HalfDeviation.lead_slope``)
* end relief       C_e max(e/l_e, 0)^p,   e = |ζ| − (b/2 − l_e), at both ends of the half
* pitch deviation  e_i of tooth i, uniform over the flank: the flank of tooth i lies e_i behind its
  nominal position (positive = gap); teeth counted in the order they engage: tooth pair n is pinion
  tooth n mod z1 with gear tooth n mod z2 (n = the pair index of :mod:`~gearbox_mbs.geometry.slices`:
  pair n is at u = φ_j − n in slice j). :func:`iso1328_pitch_deviations` draws them from a tolerance class.

Beyond the active profile (the tip corner and the flank below the SAP touched in premature contact, see
:mod:`gearbox_mbs.geometry.corner_contact`) the same formulas are extrapolated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from gearbox_mbs.errors import ParameterError, check_choice, check_int, check_real
from gearbox_mbs.geometry.involute import PairGeometry

GEARS = ("pinion", "gear")
HALVES = ("L", "R")
SHAPES = ("linear", "parabolic")
_POWER = {"linear": 1.0, "parabolic": 2.0}

#: largest modification amount accepted [m] (1 mm: far above any relief, keeps typing slips out)
MAX_AMOUNT = 1e-3


@dataclass(frozen=True)
class FlankModification:
    """Micro-geometry of the drive flank of one helix half of one gear (all amounts default to zero).

    Parameters
    ----------
    gear : 'pinion' or 'gear'
    half : 'L' or 'R' (a plain helical or spur pair has only 'L')
    tip_relief : amount C_a at the tip [m], ≥ 0
    tip_relief_start_diameter : diameter where the tip relief starts [m] (inside the active profile)
    tip_relief_start_roll_angle : roll angle ξ where it starts [rad] (give at most one of the two;
        neither = long relief from the single-pair contact boundary)
    tip_relief_shape : 'linear' or 'parabolic'
    root_relief, root_relief_start_diameter, root_relief_start_roll_angle, root_relief_shape : the same
        at the start of active profile [m, m, rad, -]
    profile_crowning : C_α at both ends of the active profile [m] (< 0 = hollow)
    profile_slope : f_Hα [m]: tip +f_Hα/2, SAP −f_Hα/2
    lead_crowning : C_β at both face ends of the half [m] (< 0 = hollow)
    helix_slope : f_Hβ [m]: −f_Hβ/2 at ζ = −b/2, +f_Hβ/2 at ζ = +b/2
    end_relief : C_e at each face end of the half [m], ≥ 0
    end_relief_length : axial length l_e of the end relief from each end [m] (> 0 when C_e > 0)
    end_relief_shape : 'linear' or 'parabolic'
    pitch_deviation : flank position deviation e_i of every tooth [m] (z values, tooth 0 first), or ()
    """

    gear: str = "pinion"
    half: str = "L"
    tip_relief: float = 0.0
    tip_relief_start_diameter: float | None = None
    tip_relief_start_roll_angle: float | None = None
    tip_relief_shape: str = "linear"
    root_relief: float = 0.0
    root_relief_start_diameter: float | None = None
    root_relief_start_roll_angle: float | None = None
    root_relief_shape: str = "linear"
    profile_crowning: float = 0.0
    profile_slope: float = 0.0
    lead_crowning: float = 0.0
    helix_slope: float = 0.0
    end_relief: float = 0.0
    end_relief_length: float = 0.0
    end_relief_shape: str = "linear"
    pitch_deviation: tuple = ()

    def __post_init__(self):
        check_choice("gear", self.gear, GEARS)
        check_choice("half", self.half, HALVES)
        for where in ("tip", "root"):
            check_real(f"{where}_relief", getattr(self, f"{where}_relief"), 0.0, MAX_AMOUNT, unit="m")
            d, xi = (getattr(self, f"{where}_relief_start_{k}") for k in ("diameter", "roll_angle"))
            if d is not None and xi is not None:
                raise ParameterError(f"{where}_relief_start_roll_angle", xi,
                                     f"give the start of the {where} relief as a diameter or a roll angle, not both")
            if d is not None:
                check_real(f"{where}_relief_start_diameter", d, 0.0, 50.0, lo_open=True, unit="m")
            if xi is not None:
                check_real(f"{where}_relief_start_roll_angle", xi, 0.0, 10.0, unit="rad")
            check_choice(f"{where}_relief_shape", getattr(self, f"{where}_relief_shape"), SHAPES)
        for name in ("profile_crowning", "profile_slope", "lead_crowning", "helix_slope"):
            check_real(name, getattr(self, name), -MAX_AMOUNT, MAX_AMOUNT, unit="m")
        check_real("end_relief", self.end_relief, 0.0, MAX_AMOUNT, unit="m")
        check_real("end_relief_length", self.end_relief_length, 0.0, 5.0, unit="m")
        if self.end_relief > 0 and self.end_relief_length <= 0:
            raise ParameterError("end_relief_length", self.end_relief_length,
                                 "must be > 0 m when end_relief is given")
        check_choice("end_relief_shape", self.end_relief_shape, SHAPES)
        try:
            pitch = tuple(float(check_real(f"pitch_deviation[{i}]", v, -MAX_AMOUNT, MAX_AMOUNT, unit="m"))
                          for i, v in enumerate(self.pitch_deviation))
        except TypeError:
            raise ParameterError("pitch_deviation", self.pitch_deviation,
                                 "must be a sequence of per-tooth deviations [m]") from None
        object.__setattr__(self, "pitch_deviation", pitch)

    @property
    def is_zero(self) -> bool:
        """True when the flank is unmodified."""
        return all(getattr(self, f.name) in (0.0, None, ()) for f in fields(self)
                   if f.name not in ("gear", "half") and not f.name.endswith("_shape"))


def symmetric_modifications(gears=GEARS, halves=HALVES, **amounts) -> list[FlankModification]:
    """The same :class:`FlankModification` fields ``amounts`` (SI) on every gear of ``gears`` and every half
    of ``halves`` — e.g. ``symmetric_modifications(tip_relief=20e-6, lead_crowning=10e-6)``."""
    return [FlankModification(gear=g, half=h, **amounts) for g in gears for h in halves]


# ------------------------------------------------------------------------------------------ profile layout
@dataclass(frozen=True)
class ProfileLayout:
    """Roll lengths [m] of the active profile of one gear in this mesh.

    Attributes
    ----------
    gear : 'pinion' or 'gear'
    rb : base radius [m]
    rho_sap, rho_tip : start of active profile and tip [m]
    rho_single_tip, rho_single_root : the single-pair contact boundary next to the tip and to the SAP [m]
    """

    gear: str
    rb: float
    rho_sap: float
    rho_tip: float
    rho_single_tip: float
    rho_single_root: float

    def roll_length_at_diameter(self, d: float) -> float:
        """ρ = √((d/2)² − r_b²) [m] for a diameter d [m]."""
        return math.sqrt(max(0.25 * d * d - self.rb ** 2, 0.0))


def roll_lengths(geometry: PairGeometry, u) -> tuple[np.ndarray, np.ndarray]:
    """Roll lengths (ρ1, ρ2) [m] on the pinion and the gear of the contact point at roll position u
    [base pitches from the start of contact] on the (extended) path of contact."""
    rho1 = _rho_a(geometry) + np.asarray(u, float) * geometry.p_bt
    t12 = geometry.center_distance * math.sin(geometry.alpha_wt)
    return rho1, (rho1 + t12) if geometry.internal else (t12 - rho1)


def _rho_a(geometry: PairGeometry) -> float:
    """Pinion roll length of the start of contact A: r_b1 tan α_wt − g_f [m]."""
    return geometry.rb1 * math.tan(geometry.alpha_wt) - geometry.g_f


def profile_layout(geometry: PairGeometry, gear: str) -> ProfileLayout:
    """:class:`ProfileLayout` of ``gear`` ('pinion' or 'gear') in the mesh ``geometry``."""
    check_choice("gear", gear, GEARS)
    ea = geometry.eps_alpha
    r1, r2 = roll_lengths(geometry, np.array([0.0, ea, 1.0, ea - 1.0]))
    if gear == "pinion":
        return ProfileLayout("pinion", geometry.rb1, float(r1[0]), float(r1[1]), float(r1[2]), float(r1[3]))
    return ProfileLayout("gear", geometry.rb2, float(r2[1]), float(r2[0]), float(r2[3]), float(r2[2]))


def _relief_start(mod: FlankModification, where: str, lay: ProfileLayout) -> float:
    """Start roll length ρ_s [m] of the tip or root relief, checked to lie inside the active profile."""
    d = getattr(mod, f"{where}_relief_start_diameter")
    xi = getattr(mod, f"{where}_relief_start_roll_angle")
    lo, hi = sorted((lay.rho_sap, lay.rho_tip))
    if d is not None:
        rho, field, value = lay.roll_length_at_diameter(d), f"{where}_relief_start_diameter", d
        d_lo, d_hi = sorted(2.0 * math.hypot(lay.rb, r) for r in (lo, hi))
        valid = f"must lie on the active profile of the {mod.gear}: [{d_lo:.6g}, {d_hi:.6g}] m"
    elif xi is not None:
        rho, field, value = lay.rb * xi, f"{where}_relief_start_roll_angle", xi
        valid = f"must lie on the active profile of the {mod.gear}: [{lo / lay.rb:.6g}, {hi / lay.rb:.6g}] rad"
    else:
        return lay.rho_single_tip if where == "tip" else lay.rho_single_root
    end = lay.rho_tip if where == "tip" else lay.rho_sap
    if not (lo - 1e-12 <= rho <= hi + 1e-12) or abs(rho - end) < 1e-9 * max(abs(hi - lo), 1e-12):
        raise ParameterError(field, value, valid + (" (and not at its end)" if lo <= rho <= hi else ""))
    return float(rho)


class ResolvedFlank:
    """A :class:`FlankModification` with its start points turned into roll lengths for one mesh; call it
    as ``flank(rho, zeta, tooth)`` → gap [m] (see :func:`flank_gap`)."""

    def __init__(self, mod: FlankModification, geometry: PairGeometry):
        if not isinstance(mod, FlankModification):
            raise ParameterError("modifications", type(mod).__name__, "must hold FlankModification items")
        self.mod, self.layout = mod, profile_layout(geometry, mod.gear)
        z = geometry.z1 if mod.gear == "pinion" else geometry.z2
        if mod.pitch_deviation and len(mod.pitch_deviation) != z:
            raise ParameterError("pitch_deviation", f"{len(mod.pitch_deviation)} values",
                                 f"must give one deviation per tooth of the {mod.gear} ({z})")
        self.z, self.face_width = z, geometry.face_width
        self.pitch = np.asarray(mod.pitch_deviation, float)
        lay = self.layout
        self.tip_start = _relief_start(mod, "tip", lay) if mod.tip_relief else None
        self.root_start = _relief_start(mod, "root", lay) if mod.root_relief else None

    def profile(self, rho) -> np.ndarray:
        """Gap of the profile modifications at roll lengths ρ [m] → [m]."""
        m, lay = self.mod, self.layout
        rho = np.asarray(rho, float)
        g = np.zeros_like(rho)
        if self.tip_start is not None:
            t = (rho - self.tip_start) / (lay.rho_tip - self.tip_start)
            g = g + m.tip_relief * np.maximum(t, 0.0) ** _POWER[m.tip_relief_shape]
        if self.root_start is not None:
            t = (rho - self.root_start) / (lay.rho_sap - self.root_start)
            g = g + m.root_relief * np.maximum(t, 0.0) ** _POWER[m.root_relief_shape]
        if m.profile_crowning or m.profile_slope:
            la = lay.rho_tip - lay.rho_sap
            s = (rho - 0.5 * (lay.rho_tip + lay.rho_sap)) / la
            g = g + m.profile_crowning * (2.0 * s) ** 2 + m.profile_slope * s
        return g

    def profile_derivative(self, rho) -> np.ndarray:
        """d(:meth:`profile`)/dρ at roll lengths ρ [m] → [m/m] (one-sided at the start of a linear relief)."""
        return self.profile_with_derivative(rho)[1]

    def profile_with_derivative(self, rho) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`profile` [m], :meth:`profile_derivative` [m/m]) at roll lengths ρ [m], in one pass."""
        m, lay = self.mod, self.layout
        rho = np.asarray(rho, float)
        g = np.zeros_like(rho)
        d = np.zeros_like(rho)
        for start, end, amount, shape in ((self.tip_start, lay.rho_tip, m.tip_relief, m.tip_relief_shape),
                                          (self.root_start, lay.rho_sap, m.root_relief, m.root_relief_shape)):
            if start is None:
                continue
            span = end - start
            t = np.maximum((rho - start) / span, 0.0)
            if shape == "linear":
                g = g + amount * t
                d = d + (amount / span) * (t > 0)
            else:
                g = g + amount * t * t
                d = d + (2.0 * amount / span) * t
        if m.profile_crowning or m.profile_slope:
            la = lay.rho_tip - lay.rho_sap
            s = (rho - 0.5 * (lay.rho_tip + lay.rho_sap)) / la
            g = g + m.profile_crowning * (2.0 * s) ** 2 + m.profile_slope * s
            d = d + (8.0 * m.profile_crowning * s + m.profile_slope) / la
        return g, d

    def lead(self, zeta) -> np.ndarray:
        """Gap of the lead modifications at axial positions ζ [m] (from the half centre) → [m]."""
        m, b = self.mod, self.face_width
        zeta = np.asarray(zeta, float)
        g = m.lead_crowning * (2.0 * zeta / b) ** 2 + m.helix_slope * zeta / b
        if m.end_relief:
            e = (np.abs(zeta) - (0.5 * b - m.end_relief_length)) / m.end_relief_length
            g = g + m.end_relief * np.maximum(e, 0.0) ** _POWER[m.end_relief_shape]
        return g

    def tooth(self, pair_index) -> np.ndarray | float:
        """Pitch-deviation gap of the tooth of pair ``pair_index`` (integers) [m]."""
        if not self.pitch.size:
            return 0.0
        return self.pitch[np.mod(np.asarray(pair_index, np.int64), self.z)]

    def __call__(self, rho, zeta, pair_index) -> np.ndarray:
        return self.profile(rho) + self.lead(zeta) + self.tooth(pair_index)


def resolve_modifications(mods, geometry: PairGeometry, half: str) -> tuple[list, list]:
    """The :class:`ResolvedFlank` s of ``half`` of the pinion and of the gear (other halves skipped; the
    items are checked against ``geometry``: relief starts on the active profile, one pitch value a tooth)."""
    check_choice("half", half, HALVES)
    out = {"pinion": [], "gear": []}
    for m in mods:
        r = ResolvedFlank(m, geometry)  # checks the type and the geometry of every item
        if m.half == half:
            out[m.gear].append(r)
    return out["pinion"], out["gear"]


def flank_gap(flanks, rho, zeta, pair_index) -> np.ndarray:
    """Sum of the gaps [m] of resolved flanks (one gear) at roll lengths ρ [m], axial positions ζ [m] and
    tooth-pair indices (broadcast together)."""
    g = np.zeros(np.broadcast(np.asarray(rho), np.asarray(zeta), np.asarray(pair_index)).shape)
    for f in flanks:
        g = g + f(rho, zeta, pair_index)
    return g


def pair_gap(mods, geometry: PairGeometry, half: str, u, zeta, pair_index) -> np.ndarray:
    """Gap [m] of tooth pair ``pair_index`` of ``half`` at roll position u [base pitches from the start of
    contact] and axial position ζ [m] (arrays broadcast): the pinion's and the gear's modifications of that
    half at their contact point on the path of contact, along the transverse line of action."""
    pin, gear = resolve_modifications(mods, geometry, half)
    rho1, rho2 = roll_lengths(geometry, u)
    return flank_gap(pin, rho1, zeta, pair_index) + flank_gap(gear, rho2, zeta, pair_index)


# ------------------------------------------------------------------------------------------ ISO 1328
def iso1328_pitch_tolerances(reference_diameter: float, normal_module: float, grade: int) -> dict:
    """ISO 1328-1:2013 single and total cumulative pitch tolerances [m] of a flank tolerance class.

    f_pT = (0.001 d + 0.4 m_n + 5) √2^(A−5) µm (eq. 5), F_pT = (0.002 d + 0.55 √d + 0.7 m_n + 12) √2^(A−5)
    µm (eq. 6), d and m_n in mm, rounded as the standard does (to 0.1 µm below 10 µm, else to 1 µm).
    ``reference_diameter`` d [m], ``normal_module`` m_n [m], ``grade`` A = 1…11.
    """
    a = check_int("grade", grade, 1, 11)
    d = check_real("reference_diameter", reference_diameter, 5e-3, 15.0, unit="m (ISO 1328-1: 5 mm … 15 m)") * 1e3
    mn = check_real("normal_module", normal_module, 0.5e-3, 70e-3, unit="m (ISO 1328-1: 0.5 … 70 mm)") * 1e3
    step = math.sqrt(2.0) ** (a - 5)

    def rnd(v):
        return round(v, 1) if v < 10.0 else float(round(v))

    return {"f_pT": rnd((0.001 * d + 0.4 * mn + 5.0) * step) * 1e-6,
            "F_pT": rnd((0.002 * d + 0.55 * math.sqrt(d) + 0.7 * mn + 12.0) * step) * 1e-6}


def iso1328_pitch_deviations(geometry: PairGeometry, gear: str, grade: int, seed: int) -> tuple[tuple, dict]:
    """Per-tooth flank position deviations of ``gear`` drawn within ISO 1328-1 class ``grade``.

    Single pitch deviations f_pt,i uniform in ±f_pT, the mean removed (the pitches close around the gear),
    cumulated to F_p,k = Σ_{i ≤ k} f_pt,i and the whole set scaled down where needed so that
    max |f_pt,i| ≤ f_pT and the range of F_p ≤ F_pT. The values are arcs on the reference circle; along the
    base tangent they are × cos α_t, and the mean position is taken as nominal.

    Parameters
    ----------
    geometry : the mesh
    gear : 'pinion' or 'gear'
    grade : ISO 1328-1 flank tolerance class A, 1…11 [-]
    seed : seed of ``numpy.random.default_rng`` [-] (recorded in the returned info)

    Returns
    -------
    (deviations, info) : z values [m] for :attr:`FlankModification.pitch_deviation`, and a dict with the
    tolerances f_pT, F_pT [m], the largest drawn |f_pt| and the range of F_p [m] (arcs), grade and seed
    """
    check_choice("gear", gear, GEARS)
    s = check_int("seed", seed, 0, 2**63 - 1)
    z = geometry.z1 if gear == "pinion" else geometry.z2
    d = geometry.d1 if gear == "pinion" else geometry.d2
    tol = iso1328_pitch_tolerances(d, geometry.normal_module, grade)
    rng = np.random.default_rng(s)
    f = rng.uniform(-1.0, 1.0, z) * tol["f_pT"]
    f -= f.mean()
    cum = np.concatenate([[0.0], np.cumsum(f)[:-1]])  # tooth 0 is the reference
    scale = min(1.0, tol["f_pT"] / max(np.abs(f).max(), 1e-300), tol["F_pT"] / max(np.ptp(cum), 1e-300))
    f, cum = f * scale, cum * scale
    dev = (cum - cum.mean()) * math.cos(geometry.alpha_t)
    info = dict(tol, grade=int(grade), seed=s, gear=gear, f_pt_max=float(np.abs(f).max()), F_p=float(np.ptp(cum)))
    return tuple(float(v) for v in dev), info
