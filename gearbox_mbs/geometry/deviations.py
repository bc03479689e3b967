"""Tooth and mounting deviations as per-slice gap functions along the tooth normal (pure numpy).

Convention: the gap g_j [m] of slice j is measured along the tooth normal n of the half; positive gap =
material missing = less compression. With the rigid approach x_j of slice j (the kinematic part of
δ_j in the mesh element, see ``shared/notes/mesh-element.md``) the drive-flank force is
k_j (x_j − g_j)₊ and, with the half normal backlash b_n, the back-flank force is
k_j (−x_j − 2 b_n − g_back_j)₊ (``flank='back'``).

Each :class:`HalfDeviation` acts on one half ('L' or 'R'; a plain helical pair has only 'L') of one
gear ('pinion' or 'gear'). Frame: as :func:`gearbox_mbs.geometry.involute.mesh_frame` — e_c from the
pinion axis to the gear axis, e_t = e_z × e_c, transverse line of action t (direction of the force of
the pinion on the gear), out-of-plane direction p = t × e_z, normal n = cos β_b t + s sin β_b e_z
(s = ``slices.hand``). ζ is the axial position from the half centre. Angles θ of the shafts are the
global counter-clockwise rotation angles about +z [rad]; the mesh phase is φ = d z1 θ_pinion / (2π)
(d = ``drive_sign``, so φ grows with time), and every φ-dependence is reported in ``dg_dtheta_pinion``
(dφ/dθ_pinion = d z1 / (2π)).

Contributions (derivations in the docstrings of the helpers):

* static transmission error  g = Σ_h A_h cos(2π h φ_half + ϕ_h), uniform over the face
  (φ_half = φ + phase offset of the half).
* lead crowning              g = C_c (2ζ/b)²  (C_c at both ends, 0 at the centre).
* lead slope                 g = f_Hβ ζ / b   (±f_Hβ/2 at the ends; positive = relieved at +ζ).
* profile slope              g = ± f_Hα (u/ε_α − ½) per tooth pair at roll position u (base pitches
  from the start of contact), stiffness-weighted over the pairs in contact of the slice (exact for
  parallel springs all in contact); + for the pinion (relieved at its tip, u = ε_α), − for the gear
  (its tip is at u = 0).
* axis tilt                  the axis of the half leans by λ = γ_in t + γ_out p (small angles, pivot at
  the half centre): a flank point moves by ζ λ − (λ·r_c) e_z (r_c = contact point from the gear
  centre), so along n:  d·n = ζ cos β_b γ_in − s sin β_b (λ·r_c). The pinion's gap is −d·n, the
  gear's +d·n. The in-plane tilt therefore gives the linear lead mismatch ±γ_in (b/2) cos β_b at the
  ends; the out-of-plane tilt gives no first-order linear gap (p ⟂ n), only the uniform axial
  term s sin β_b γ_out (p·r_c) (≈ ∓ r_b γ_out sin β_b), which shifts load between the halves of a
  herringbone gear. r_c is taken at the middle of the path of contact. ``tilt_rotating=True`` lets λ
  turn with that gear's shaft (a half mounted tilted on its shaft: gap at the shaft frequency).
* eccentricity               centre offset E = e (cos(θ+ψ) e_c + sin(θ+ψ) e_t) of the half turning with
  its shaft angle θ: d·n = E·n = cos β_b E·t; pinion gap −cos β_b E·t, gear gap +cos β_b E·t;
  for an external mesh driven counter-clockwise E·t = e sin(θ + ψ + α_wt); dE/dθ = e_z × E.
* backlash                   :func:`half_normal_backlash`: b_n = j_t cos α_wt cos β_b / 2.
* tooth micro-geometry       ``modification``: a :class:`~gearbox_mbs.geometry.tooth_modifications.FlankModification`
  of the drive flank (tip and root relief, profile crowning and slope, lead crowning, helix slope, end
  relief, per-tooth pitch deviations; amounts transverse, so along n they count cos β_b times). Its lead
  part g_lead(ζ) is phase-independent. Its profile and pitch part differs per tooth pair: pair n of slice j
  sits at roll position u = φ_j − n with the gap g_n(u) of :func:`~gearbox_mbs.geometry.tooth_modifications.pair_gap`.
  The slice has one spring (stiffness k_j = Σ_n k_jn, the strip integrals of the single-pair shape of
  :mod:`~gearbox_mbs.geometry.slices`), so the slice gap is the stiffness-weighted mean
  g_j = cos β_b (Σ_n k_jn g_n / Σ_n k_jn + g_lead(ζ_j)) (:func:`modification_gap`). Then
  k_j (x − g_j) = Σ_n k_jn (x − g_n): exact as long as every pair of the slice that carries stiffness
  touches (loads above the design load of a relief, the usual operating range); when a relieved pair
  lifts off, the slice law keeps pulling on it (a tension spring of that pair) and the loaded STE of
  :mod:`~gearbox_mbs.geometry.loaded_contact` is the exact reference. Contact beyond the path of contact
  (corner contact) is not represented (the slices carry no stiffness outside [0, ε_α]).

Back flank (``flank='back'``). The mesh element measures the back flank along its own normal
n_b = cos β_b t_b + s sin β_b e_z, t_b = the line of action mirrored at the centre line (its e_c component
reversed), with the back-flank clearance x_b + 2 b_n + g_back (x_b = rigid approach along n_b; contact
for < 0). A rigid displacement d of a flank point (tilt, eccentricity) is the same as moving that gear
body, so g_back = +n_b·d for the pinion and −n_b·d for the gear, with d taken at the mirrored contact
point (the mid-path point reflected at the centre line). Against the drive flank this is *not* a plain
sign flip: n_b·d = −n·d + 2 cos β_b sin α_wt (d·e_p) (+ the lever of the mirrored point for a tilt), so
a radial offset along the centre line closes (or opens) both flanks together — the centre distance
changes. The modifications (crowning, lead and profile slope) are taken as symmetric on both flanks
and keep their sign; the static TE and the ``modification`` (a drive-flank micro-geometry) act on the
drive flank only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from gearbox_mbs.errors import ParameterError, check_bool, check_choice, check_int, check_real
from gearbox_mbs.geometry.involute import PairGeometry, mesh_frame
from gearbox_mbs.geometry.slices import HelixSlices
from gearbox_mbs.geometry.tooth_modifications import FlankModification, ResolvedFlank, roll_lengths

GEARS = ("pinion", "gear")
HALVES = ("L", "R")


def half_normal_backlash(geometry: PairGeometry, backlash_transverse: float) -> float:
    """Half normal backlash b_n [m] from the circumferential (transverse) backlash j_t [m] at the working
    pitch circle: along the transverse line of action j_t cos α_wt, normal to the flank × cos β_b, so
    the full normal backlash is j_bn = j_t cos α_wt cos β_b (ISO 21771) and b_n = j_bn / 2."""
    check_real("backlash_transverse", backlash_transverse, 0.0, 0.05, unit="m")
    return 0.5 * backlash_transverse * math.cos(geometry.alpha_wt) * math.cos(geometry.beta_b)


@dataclass(frozen=True)
class HalfDeviation:
    """Deviations of one half of one gear (all default to zero).

    Parameters
    ----------
    gear : 'pinion' or 'gear'
    half : 'L' or 'R'
    te_harmonics : static transmission error as ((h, A_h [m], ϕ_h [rad]), …), g = Σ A_h cos(2π h φ + ϕ_h)
    crowning : lead crowning C_c [m] (gap at the ends of the face width; < 0 = hollow)
    tilt_in_plane : axis lean in the plane of action γ_in [rad] (axis end at +ζ moves along +t)
    tilt_out_of_plane : axis lean out of the plane of action γ_out [rad] (along p = t × e_z)
    tilt_rotating : False = fixed misalignment; True = the lean turns with the gear's shaft (γ given at θ = 0)
    eccentricity : centre offset e [m] of the half, turning with its shaft
    eccentricity_phase : ψ [rad], the offset points along e_c at θ + ψ = 0
    lead_slope : f_Hβ [m], gap from −f_Hβ/2 at ζ = −b/2 to +f_Hβ/2 at ζ = +b/2
    profile_slope : f_Hα [m], tip of this gear relieved by f_Hα/2, start of active profile by −f_Hα/2
    modification : drive-flank micro-geometry of this gear and half: a
        :class:`~gearbox_mbs.geometry.tooth_modifications.FlankModification` (its gear and half must be these),
        or its non-default fields as a mapping or (name, value) pairs; amounts transverse [m]. Stored as the
        sorted (name, value) pairs (JSON-able); :attr:`flank_modification` gives the object back.
    """

    gear: str = "pinion"
    half: str = "L"
    te_harmonics: tuple = ()
    crowning: float = 0.0
    tilt_in_plane: float = 0.0
    tilt_out_of_plane: float = 0.0
    tilt_rotating: bool = False
    eccentricity: float = 0.0
    eccentricity_phase: float = 0.0
    lead_slope: float = 0.0
    profile_slope: float = 0.0
    modification: tuple = ()

    def __post_init__(self):
        check_choice("gear", self.gear, GEARS)
        check_choice("half", self.half, HALVES)
        try:
            harm = tuple(tuple(h) for h in self.te_harmonics)
        except TypeError:
            raise ParameterError("te_harmonics", self.te_harmonics,
                                 "must be a sequence of (order, amplitude [m], phase [rad]) triples") from None
        for i, h in enumerate(harm):
            if len(h) != 3:
                raise ParameterError(f"te_harmonics[{i}]", h, "must be (order, amplitude [m], phase [rad])")
            check_int(f"te_harmonics[{i}].order", h[0], 1, 1000)
            check_real(f"te_harmonics[{i}].amplitude", h[1], -1e-2, 1e-2, unit="m")
            check_real(f"te_harmonics[{i}].phase", h[2], -1e3, 1e3, unit="rad")
        object.__setattr__(self, "te_harmonics", tuple((int(h[0]), float(h[1]), float(h[2])) for h in harm))
        check_real("crowning", self.crowning, -1e-2, 1e-2, unit="m")
        check_real("tilt_in_plane", self.tilt_in_plane, -0.1, 0.1, unit="rad")
        check_real("tilt_out_of_plane", self.tilt_out_of_plane, -0.1, 0.1, unit="rad")
        check_bool("tilt_rotating", self.tilt_rotating)
        check_real("eccentricity", self.eccentricity, 0.0, 0.05, unit="m")
        check_real("eccentricity_phase", self.eccentricity_phase, -1e3, 1e3, unit="rad")
        check_real("lead_slope", self.lead_slope, -1e-2, 1e-2, unit="m")
        check_real("profile_slope", self.profile_slope, -1e-2, 1e-2, unit="m")
        object.__setattr__(self, "modification", _modification_pairs(self.modification, self.gear, self.half))

    @property
    def flank_modification(self) -> FlankModification | None:
        """The :class:`~gearbox_mbs.geometry.tooth_modifications.FlankModification` of ``modification``
        (``None`` when there is none)."""
        if not self.modification:
            return None
        return FlankModification(gear=self.gear, half=self.half, **dict(self.modification))


def _modification_pairs(mod, gear: str, half: str) -> tuple:
    """Canonical (name, value) pairs of the non-default fields of a drive-flank modification (see
    :class:`HalfDeviation`), checked by building the :class:`FlankModification`."""
    if isinstance(mod, FlankModification):
        for key, want in (("gear", gear), ("half", half)):
            if getattr(mod, key) != want:
                raise ParameterError(f"modification.{key}", getattr(mod, key),
                                     f"must be the deviation's {key} {want!r}")
        fm = mod
    else:
        try:
            items = dict(mod.items()) if hasattr(mod, "items") else dict(tuple(p) for p in mod)
        except (TypeError, ValueError):
            raise ParameterError("modification", mod, "must be a FlankModification, a mapping or (name, value) "
                                 "pairs of its fields") from None
        bad = sorted(set(items) - {f.name for f in fields(FlankModification)} | (set(items) & {"gear", "half"}))
        if bad:
            raise ParameterError("modification", bad, "unknown FlankModification fields (gear and half are "
                                 "the deviation's own)")
        fm = FlankModification(gear=gear, half=half, **items)
    default = FlankModification(gear=gear, half=half)
    return tuple((f.name, getattr(fm, f.name)) for f in fields(FlankModification)
                 if f.name not in ("gear", "half") and getattr(fm, f.name) != getattr(default, f.name))


def modification_deviations(mods) -> tuple:
    """One :class:`HalfDeviation` per :class:`~gearbox_mbs.geometry.tooth_modifications.FlankModification` of
    ``mods`` (same gear and half), ready for a scenario's ``deviations`` — e.g.
    ``modification_deviations(symmetric_modifications(tip_relief=40e-6))``."""
    out = []
    for m in mods:
        if not isinstance(m, FlankModification):
            raise ParameterError("mods", type(m).__name__, "must hold FlankModification items")
        out.append(HalfDeviation(gear=m.gear, half=m.half, modification=m))
    return tuple(out)


def _frame(geom: PairGeometry, hand: int, drive_sign: int):
    """Mesh frame, drive and back normals n, n_b, out-of-plane p, and the drive/back contact points from
    the pinion and the gear centre (dicts keyed 'pinion'/'gear', [m])."""
    fr = mesh_frame(geom, (1.0, 0.0), drive_sign)
    t, e_z, e_c, e_p = fr["t"], fr["e_z"], fr["e_c"], fr["e_p"]
    n = math.cos(geom.beta_b) * t + hand * math.sin(geom.beta_b) * e_z
    p = np.cross(t, e_z)
    # back flank: line of action mirrored at the centre line (component along e_p reversed)
    t_b = t - 2.0 * float(t @ e_p) * e_p
    n_b = math.cos(geom.beta_b) * t_b + hand * math.sin(geom.beta_b) * e_z
    # mid-path contact point from the pinion centre: pitch point + (g_a − g_f)/2 along t; the back flank's
    # is its mirror image at the centre line (the tip circles cut the mirrored line at the mirrored points)
    c = fr["pitch_point"] + 0.5 * (geom.g_a - geom.g_f) * t
    e_t = fr["e_t"]
    c_b = c - 2.0 * float(c @ e_t) * e_t
    r_c = {"pinion": c, "gear": c - geom.center_distance * e_c}
    r_cb = {"pinion": c_b, "gear": c_b - geom.center_distance * e_c}
    return fr, n, p, r_c, n_b, r_cb


def _lean_gap(lam, sgn: float, zeta, n, rc):
    """Gap (S,) [m] of an axis lean λ [rad] (linear in λ): sgn (ζ λ·n − (λ·r_c) n_z), the flank-point
    displacement ζ λ − (λ·r_c) e_z projected on ``n``; drive flank sgn = −1 pinion, +1 gear (back flank:
    ``n`` = n_b, ``rc`` = mirrored contact point, sgn = +1 pinion, −1 gear)."""
    return sgn * (zeta * float(lam @ n) - float(lam @ rc) * n[2])


def _te(harmonics, phi: float) -> tuple[float, float]:
    """Static TE Σ A_h cos(2π h φ + ϕ_h) [m] and its derivative w.r.t. φ [m/cycle] at phase φ [cycles]."""
    g = dg = 0.0
    for h, a, ph in harmonics:
        arg = 2.0 * math.pi * h * phi + ph
        g += a * math.cos(arg)
        dg -= a * 2.0 * math.pi * h * math.sin(arg)
    return g, dg


def _rot(v, angle):
    """Rotate a transverse vector v counter-clockwise about e_z by ``angle`` [rad]; also return dv/dangle."""
    ca, sa = math.cos(angle), math.sin(angle)
    w = np.array([ca * v[0] - sa * v[1], sa * v[0] + ca * v[1], 0.0])
    return w, np.array([-w[1], w[0], 0.0])


def tilt_gap(dev: HalfDeviation, slices: HelixSlices, theta: float, drive_sign: int = 1, flank: str = "drive"):
    """Gap of an axis tilt, (S,) [m], and its derivative w.r.t. the tilted gear's shaft angle [m/rad].

    d·n = ζ λ·n − (λ·r_c) s sin β_b with λ = γ_in t + γ_out p (rotated by θ if ``tilt_rotating``);
    gap = −d·n for the pinion, +d·n for the gear (derivation in the module docstring); ``flank='back'``:
    +d·n_b for the pinion, −d·n_b for the gear, d at the mirrored contact point.
    """
    check_choice("flank", flank, ("drive", "back"))
    geom = slices.geometry
    fr, n, p, r_c, n_b, r_cb = _frame(geom, slices.hand, drive_sign)
    lam0 = dev.tilt_in_plane * fr["t"] + dev.tilt_out_of_plane * p
    if dev.tilt_rotating:
        lam, dlam = _rot(lam0, theta)
    else:
        lam, dlam = lam0, np.zeros(3)
    sgn = -1.0 if dev.gear == "pinion" else 1.0
    if flank == "back":
        sgn, n, rc = -sgn, n_b, r_cb[dev.gear]
    else:
        rc = r_c[dev.gear]
    return _lean_gap(lam, sgn, slices.zeta, n, rc), _lean_gap(dlam, sgn, slices.zeta, n, rc)


def eccentricity_gap(dev: HalfDeviation, slices: HelixSlices, theta: float, drive_sign: int = 1,
                     flank: str = "drive"):
    """Gap of a rotating centre offset, (S,) [m] (uniform), and d/dθ of that gear's shaft angle [m/rad]:
    g = ∓ E·n with E = e (cos(θ+ψ) e_c + sin(θ+ψ) e_t), − for the pinion, + for the gear; ``flank='back'``:
    g_back = ± E·n_b (+ for the pinion)."""
    check_choice("flank", flank, ("drive", "back"))
    fr, n, _, _, n_b, _ = _frame(slices.geometry, slices.hand, drive_sign)
    e0 = dev.eccentricity * fr["e_c"]
    e_vec, de = _rot(e0, theta + dev.eccentricity_phase)
    sgn = -1.0 if dev.gear == "pinion" else 1.0
    if flank == "back":
        sgn, n = -sgn, n_b
    s = slices.n_slices
    return np.full(s, sgn * float(e_vec @ n)), np.full(s, sgn * float(de @ n))


def te_gap(dev: HalfDeviation, slices: HelixSlices, mesh_phase: float):
    """Static TE gap (S,) [m] (uniform) and its derivative w.r.t. the mesh phase [m/cycle]."""
    g, dg = _te(dev.te_harmonics, float(mesh_phase) + slices.phase_offset)
    s = slices.n_slices
    return np.full(s, g), np.full(s, dg)


def profile_slope_gap(dev: HalfDeviation, slices: HelixSlices, mesh_phase: float):
    """Profile-slope gap (S,) [m] and derivative w.r.t. the mesh phase [m/cycle].

    Pair m of slice j is at roll position u = frac(φ_j) + m; its gap is ± f_Hα (u/ε_α − ½), and the
    slice gap is the single-pair-stiffness-weighted mean Σ w g / Σ w (w = shape f(u) at the slice centre).
    """
    sh = slices._shape
    ea = slices.geometry.eps_alpha
    sgn = 1.0 if dev.gear == "pinion" else -1.0
    pj = slices.slice_phase(float(mesh_phase))
    fr = pj - np.floor(pj)
    sw = swg = sdw = sdwg = sdg = 0.0
    for m in range(sh.n_terms):
        u = fr + m
        w, dw = sh.f(u), sh.df(u)
        gm = sgn * dev.profile_slope * (u / ea - 0.5)
        dgm = sgn * dev.profile_slope / ea
        sw = sw + w
        swg = swg + w * gm
        sdw = sdw + dw
        sdwg = sdwg + dw * gm + w * dgm
        sdg = sdg + np.where(w > 0, dgm, 0.0)
    ok = sw > 1e-12
    sw_safe = np.where(ok, sw, 1.0)
    g = np.where(ok, swg / sw_safe, 0.0)
    dg = np.where(ok, (sdwg * sw_safe - swg * sdw) / sw_safe**2, 0.0)
    return g, dg


def pair_weights(slices: HelixSlices, mesh_phase: float):
    """The tooth pairs of every slice and their shares of the slice stiffness at mesh phase φ [cycles].

    Pair n of slice j sits at roll position u = φ_j − n [base pitches from the start of contact]; its
    stiffness is the strip integral of the single-pair shape, k_jn = k_s w_jn with
    w = (I(u + Δ/2) − I(u − Δ/2))/Δ (I = ∫f, Δ the slice span; ``average=False``: w = f(u)), so that
    Σ_n k_jn is exactly :meth:`HelixSlices.stiffness`.

    Returns
    -------
    u : (S, M) roll positions [base pitches];  pair : (S, M) pair indices n [-] (int);
    w, dw_dphase : (S, M) weights [-] and their derivatives w.r.t. φ [1/cycle] (0 for pairs off the strip)
    """
    sh = slices._shape
    pj = slices.slice_phase(float(mesh_phase))
    n0 = np.floor(pj)
    h = 0.5 * slices.slice_span if slices.average and slices.slice_span > 1e-12 else 0.0
    m = np.arange(-math.ceil(h), math.ceil(sh.ea + h) + 1)   # every pair whose strip can overlap [0, ε_α]
    u = (pj - n0)[:, None] + m[None, :]
    if h > 0.0:
        ends = np.concatenate((u + h, u - h), axis=1)          # both strip ends in one evaluation
        c, f = sh.cum(ends), sh.f(ends)
        nm = len(m)
        w = (c[:, :nm] - c[:, nm:]) / (2.0 * h)
        dw = (f[:, :nm] - f[:, nm:]) / (2.0 * h)
    else:
        w, dw = sh.f(u), sh.df(u)
    return u, n0.astype(np.int64)[:, None] - m[None, :], w, dw


def _flank_of(dev: HalfDeviation, slices: HelixSlices) -> ResolvedFlank | None:
    return ResolvedFlank(dev.flank_modification, slices.geometry) if dev.modification else None


_PAIRS_LAST: dict = {}


def _pairs_at(slices: HelixSlices, mesh_phase: float):
    """:func:`pair_weights` with the roll lengths (ρ1, ρ2) [m] of the pairs and the weight sums (S,)
    (Σ w, with 1 where it vanishes, and Σ dw/dφ); the last phase of each slices object is remembered (the
    mesh element asks for the force and the Jacobian at the same state). The arrays are shared: read only."""
    key = id(slices)
    hit = _PAIRS_LAST.get(key)
    if hit is not None and hit[0] is slices and hit[1] == mesh_phase:
        return hit[2]
    u, pair, w, dw = pair_weights(slices, mesh_phase)
    rho1, rho2 = roll_lengths(slices.geometry, u)
    sw = w.sum(axis=1)
    ok = sw > 1e-12
    out = (pair, w, dw, rho1, rho2, ok, np.where(ok, sw, 1.0), dw.sum(axis=1))
    if len(_PAIRS_LAST) > 256:
        _PAIRS_LAST.clear()
    _PAIRS_LAST[key] = (slices, float(mesh_phase), out)
    return out


def _weighted_profile_gap(flank: ResolvedFlank, slices: HelixSlices, mesh_phase: float, pairs=None):
    """Stiffness-weighted mean over the pairs of each slice of the profile and pitch gap of ``flank``
    (transverse) [m], and its derivative w.r.t. the mesh phase [m/cycle], (S,) each (``pairs``: the
    :func:`_pairs_at` of this phase, if already known)."""
    geom = slices.geometry
    pair, w, dw, rho1, rho2, ok, sw, sdw = _pairs_at(slices, mesh_phase) if pairs is None else pairs
    if flank.mod.gear == "pinion":
        rho, drho = rho1, geom.p_bt
    else:
        rho, drho = rho2, (geom.p_bt if geom.internal else -geom.p_bt)
    gm, dgm = flank.profile_with_derivative(rho)
    if flank.pitch.size:
        gm = gm + flank.tooth(pair)
    dgm = dgm * drho
    swg = (w * gm).sum(axis=1)
    sd = (dw * gm + w * dgm).sum(axis=1)
    g = np.where(ok, swg / sw, 0.0)
    dg = np.where(ok, (sd * sw - swg * sdw) / sw ** 2, 0.0)
    return g, dg


def modification_gap(dev: HalfDeviation, slices: HelixSlices, mesh_phase: float):
    """Drive-flank gap of ``dev.modification`` along the tooth normal, (S,) [m], and its derivative w.r.t.
    the mesh phase [m/cycle] (module docstring: cos β_b × (stiffness-weighted mean of the pair gaps +
    lead gap)); zeros without a modification."""
    s = slices.n_slices
    flank = _flank_of(dev, slices)
    if flank is None:
        return np.zeros(s), np.zeros(s)
    cb = math.cos(slices.geometry.beta_b)
    g, dg = _weighted_profile_gap(flank, slices, mesh_phase)
    return cb * (g + flank.lead(slices.zeta)), cb * dg


class _Prepared:
    """Phase-independent parts of one deviation on one half, cached (see :func:`_prepare`)."""

    __slots__ = ("dev", "slices", "mods", "tilt_c", "tilt_s", "ecc_c", "ecc_s", "tilt_cb", "tilt_sb", "ecc_cb",
                 "ecc_sb", "te", "profile", "rotating", "flank", "flank_lead", "flank_profile")


_CACHE: dict = {}


def _prepare(dev: HalfDeviation, slices: HelixSlices, drive_sign: int) -> _Prepared:
    """Gaps that do not depend on the angles, and the cos/sin coefficient arrays of those that do:
    a lean λ(θ) = cos θ λ0 + sin θ (e_z × λ0) gives g = cos θ G(λ0) + sin θ G(e_z × λ0) (G linear), the
    eccentricity g = ∓ e [cos(θ+ψ) e_c·n + sin(θ+ψ) e_t·n]; the back-flank coefficients (``*b``) likewise
    with n_b, the mirrored contact point and the opposite sign."""
    key = (id(dev), id(slices), drive_sign)
    hit = _CACHE.get(key)
    if hit is not None and hit.dev is dev and hit.slices is slices:
        return hit
    if len(_CACHE) > 4096:
        _CACHE.clear()
    fr, n, p, r_c, n_b, r_cb = _frame(slices.geometry, slices.hand, drive_sign)
    zeta, b = slices.zeta, slices.face_width
    sgn = -1.0 if dev.gear == "pinion" else 1.0
    rc = r_c[dev.gear]

    pr = _Prepared()
    pr.dev, pr.slices = dev, slices
    pr.mods = dev.crowning * (2.0 * zeta / b) ** 2 + dev.lead_slope * zeta / b
    lam0 = dev.tilt_in_plane * fr["t"] + dev.tilt_out_of_plane * p
    pr.tilt_c = _lean_gap(lam0, sgn, zeta, n, rc)
    pr.tilt_s = _lean_gap(np.cross(fr["e_z"], lam0), sgn, zeta, n, rc)
    pr.rotating = dev.tilt_rotating
    pr.ecc_c = sgn * dev.eccentricity * float(fr["e_c"] @ n)
    pr.ecc_s = sgn * dev.eccentricity * float(fr["e_t"] @ n)
    rcb = r_cb[dev.gear]
    pr.tilt_cb = _lean_gap(lam0, -sgn, zeta, n_b, rcb)
    pr.tilt_sb = _lean_gap(np.cross(fr["e_z"], lam0), -sgn, zeta, n_b, rcb)
    pr.ecc_cb = -sgn * dev.eccentricity * float(fr["e_c"] @ n_b)
    pr.ecc_sb = -sgn * dev.eccentricity * float(fr["e_t"] @ n_b)
    pr.te = dev.te_harmonics
    pr.profile = dev.profile_slope != 0.0
    pr.flank = _flank_of(dev, slices)        # drive-flank micro-geometry (checked against the geometry)
    cb = math.cos(slices.geometry.beta_b)
    pr.flank_lead = cb * pr.flank.lead(zeta) if pr.flank is not None else None
    m = dev.flank_modification
    pr.flank_profile = m is not None and bool(m.tip_relief or m.root_relief or m.profile_crowning
                                              or m.profile_slope or m.pitch_deviation)
    _CACHE[key] = pr
    return pr


def slice_gap(devs, half: str, slices: HelixSlices, mesh_phase: float, theta_pinion: float, theta_gear: float,
              drive_sign: int = 1, flank: str = "drive"):
    """Total gap of the slices of one half from a list of deviations.

    Parameters
    ----------
    devs : iterable of :class:`HalfDeviation` (those of other halves are ignored)
    half : 'L' or 'R', the half that ``slices`` describes
    slices : :class:`HelixSlices` of that half
    mesh_phase : φ = drive_sign · z1 θ_pinion / (2π) (+ any constant) [cycles]
    theta_pinion, theta_gear : global counter-clockwise shaft angles [rad]
    drive_sign : sense of the pinion drive (+1 counter-clockwise) [-]
    flank : 'drive' or 'back' (sign rules in the module docstring)

    Returns
    -------
    g : (S,) gap [m]
    dg_dtheta_pinion : (S,) [m/rad] (includes the dependence through the mesh phase)
    dg_dtheta_gear : (S,) [m/rad]
    """
    check_choice("flank", flank, ("drive", "back"))
    gs, ds1, gt, dt1, rd, rb = _gap_parts(devs, half, slices, mesh_phase, theta_pinion, theta_gear, drive_sign)
    if flank == "drive":
        return gs + gt + rd[0], ds1 + dt1 + rd[1], rd[2]
    return gs + rb[0], ds1 + rb[1], rb[2]


def slice_gap_flanks(devs, half: str, slices: HelixSlices, mesh_phase: float, theta_pinion: float,
                     theta_gear: float, drive_sign: int = 1):
    """Both flanks at once: ``slice_gap(..., flank='drive')`` followed by ``slice_gap(..., flank='back')``
    (arguments as :func:`slice_gap`), each deviation evaluated once — the 6-tuple of
    :data:`gearbox_mbs.contact.mesh_force.GapFn` [m, m/rad]."""
    gs, ds1, gt, dt1, rd, rb = _gap_parts(devs, half, slices, mesh_phase, theta_pinion, theta_gear, drive_sign)
    return gs + gt + rd[0], ds1 + dt1 + rd[1], rd[2], gs + rb[0], ds1 + rb[1], rb[2]


def _gap_parts(devs, half, slices, mesh_phase, theta_pinion, theta_gear, drive_sign):
    """The parts of the gaps: flank-symmetric modifications (g, dg/dθ_pinion) (S,), drive-flank-only
    static TE and micro-geometry (g, dg/dθ_pinion) (S,), and the rigid mounting deviations of the drive
    flank and of the back flank, each a list [g, dg/dθ_pinion, dg/dθ_gear] of (S,) arrays [m, m/rad]."""
    check_choice("half", half, HALVES)
    check_choice("drive_sign", drive_sign, (1, -1))
    if not isinstance(slices, HelixSlices):
        raise ParameterError("slices", type(slices).__name__, "must be a HelixSlices")
    s = slices.n_slices
    dphi = drive_sign * slices.geometry.z1 / (2.0 * math.pi)  # dφ/dθ_pinion [cycles/rad]
    gs, ds1 = np.zeros(s), np.zeros(s)
    gt, dt1 = np.zeros(s), np.zeros(s)                # drive flank only: static TE and micro-geometry
    rd = [np.zeros(s), np.zeros(s), np.zeros(s)]      # drive flank: g, dg/dθ_pinion, dg/dθ_gear
    rb = [np.zeros(s), np.zeros(s), np.zeros(s)]      # back flank
    pairs = None                                      # tooth pairs of the slices, found once per call
    for dev in devs:
        if not isinstance(dev, HalfDeviation):
            raise ParameterError("devs", type(dev).__name__, "must hold HalfDeviation items")
        if dev.half != half:
            continue
        pr = _prepare(dev, slices, drive_sign)
        theta = theta_pinion if dev.gear == "pinion" else theta_gear
        k = 1 if dev.gear == "pinion" else 2          # index of the shaft-angle derivative
        # modifications (both flanks)
        gs += pr.mods
        if pr.profile:
            gp, dgp = profile_slope_gap(dev, slices, mesh_phase)
            gs += gp
            ds1 += dgp * dphi
        # static TE (drive flank), uniform over the face
        if pr.te:
            g1, d1 = _te(pr.te, float(mesh_phase) + slices.phase_offset)
            gt += g1
            dt1 += d1 * dphi
        # drive-flank micro-geometry: lead part fixed, profile and pitch part weighted over the pairs
        if pr.flank is not None:
            gt += pr.flank_lead
            if pr.flank_profile:
                if pairs is None:
                    pairs = _pairs_at(slices, mesh_phase)
                gp, dgp = _weighted_profile_gap(pr.flank, slices, mesh_phase, pairs)
                cb = math.cos(slices.geometry.beta_b)
                gt += cb * gp
                dt1 += (cb * dphi) * dgp
        # rigid mounting deviations, each flank along its own normal
        for r, tc, ts, ec, es in ((rd, pr.tilt_c, pr.tilt_s, pr.ecc_c, pr.ecc_s),
                                  (rb, pr.tilt_cb, pr.tilt_sb, pr.ecc_cb, pr.ecc_sb)):
            if pr.rotating:
                c, sn = math.cos(theta), math.sin(theta)
                r[0] += c * tc + sn * ts
                r[k] += c * ts - sn * tc
            else:
                r[0] += tc
            if dev.eccentricity:
                arg = theta + dev.eccentricity_phase
                c, sn = math.cos(arg), math.sin(arg)
                r[0] += c * ec + sn * es
                r[k] += c * es - sn * ec
    return gs, ds1, gt, dt1, rd, rb


def mounting_gap_coefficients(devs, half: str, slices: HelixSlices, drive_sign: int = 1):
    """The gaps of one half as harmonics of the shaft angles, when every deviation on it is fixed (crowning,
    lead) or follows the shaft angles alone (tilt, eccentricity; no profile slope, static TE, profile or pitch
    modification, which follow the mesh phase): else None.

    Returns (2, 5, S) [m]: for the drive and the back flank the rows C, P₁, Q₁, P₂, Q₂ of
    g(θ₁, θ₂) = C + Σ_a (cos θ_a P_a + sin θ_a Q_a), dg/dθ_a = cos θ_a Q_a − sin θ_a P_a (a = 1 pinion, 2 gear)
    — read off :func:`slice_gap_flanks` at θ ∈ {0, π} and from its derivatives at 0 (exact: each term is of
    that form)."""
    mine = [d for d in devs if isinstance(d, HalfDeviation) and d.half == half]
    if any(p.profile or p.te or p.flank_profile for p in (_prepare(d, slices, drive_sign) for d in mine)):
        return None

    def at(t1, t2):
        return slice_gap_flanks(devs, half, slices, 0.0, t1, t2, drive_sign)

    g00, gp0, gpp = at(0.0, 0.0), at(math.pi, 0.0), at(math.pi, math.pi)
    out = np.empty((2, 5, slices.n_slices))
    for f, (g, d1, d2) in enumerate(((0, 1, 2), (3, 4, 5))):
        out[f] = (0.5 * (g00[g] + gpp[g]), 0.5 * (g00[g] - gp0[g]), g00[d1], 0.5 * (gp0[g] - gpp[g]), g00[d2])
    return out


def slice_gap_flanks_many(devs, half: str, slices: HelixSlices, mesh_phase, theta_pinion, theta_gear,
                          drive_sign: int = 1):
    """:func:`slice_gap_flanks` at N states at once: ``mesh_phase`` [cycles], ``theta_pinion``, ``theta_gear``
    [rad] arrays (N,) → the 6-tuple of (N, S) arrays [m, m/rad] — from :func:`mounting_gap_coefficients` where
    they exist (:func:`gaps_from_coefficients`), else state by state."""
    phase, tp, tg = (np.atleast_1d(np.asarray(a, float)) for a in (mesh_phase, theta_pinion, theta_gear))
    if not (phase.shape == tp.shape == tg.shape) or phase.ndim != 1:
        raise ParameterError("mesh_phase / theta_pinion / theta_gear", f"shapes {phase.shape} / {tp.shape} / "
                             f"{tg.shape}", "must be 1-D arrays of one length")
    coef = mounting_gap_coefficients(devs, half, slices, drive_sign)
    if coef is not None:
        return gaps_from_coefficients(coef, tp, tg)
    rows = [slice_gap_flanks(devs, half, slices, *a, drive_sign) for a in zip(phase, tp, tg)]
    return tuple(np.array([r[k] for r in rows]).reshape(phase.size, slices.n_slices) for k in range(6))


def gaps_from_coefficients(coef: np.ndarray, theta_pinion, theta_gear) -> tuple:
    """The 6-tuple of gap arrays (N, S) [m, m/rad] at shaft angles (N,) [rad] from the harmonics ``coef``
    (2, 5, S) of :func:`mounting_gap_coefficients` (the compiled kernel of the linear formulation evaluates the
    same expressions)."""
    tp, tg = np.atleast_1d(np.asarray(theta_pinion, float)), np.atleast_1d(np.asarray(theta_gear, float))
    c1, s1, c2, s2 = (f(t)[:, None] for t in (tp, tg) for f in (np.cos, np.sin))
    out = []
    for C, P1, Q1, P2, Q2 in coef:
        out += [C + c1 * P1 + s1 * Q1 + c2 * P2 + s2 * Q2, c1 * Q1 - s1 * P1, c2 * Q2 - s2 * P2]
    return tuple(out)
