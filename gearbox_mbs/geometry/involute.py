"""Cylindrical involute gear geometry after ISO 21771 for external and internal meshes (pure numpy).

Internally the ISO signed convention is used: an internal gear has a negative number of teeth and
negative diameters (``d_a = d + 2 m_n (h_a + x)`` holds for both kinds, so a positive profile shift
of a ring reduces its |d_a|); the results returned are magnitudes.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from gearbox_mbs.errors import ParameterError
from typing import TYPE_CHECKING

if TYPE_CHECKING:   # annotations only: inputs.gears validates a pair with this module
    from gearbox_mbs.inputs.gears import GearPair, HelicalGear

#: smallest normal tip thickness accepted, as a fraction of m_n (0.2 m_n is the usual design limit)
MIN_TIP_THICKNESS_COEF = 0.2


def inv(alpha):
    """Involute function inv α = tan α − α [rad]."""
    return np.tan(alpha) - alpha


def inv_inverse(value: float) -> float:
    """α [rad] with inv α = value (value ≥ 0)."""
    if value < 0:
        raise ValueError(f"involute value {value} < 0")
    if value == 0:
        return 0.0
    return brentq(lambda a: math.tan(a) - a - value, 1e-9, math.pi / 2 - 1e-9, xtol=1e-15, rtol=1e-15)


def transverse_pressure_angle(alpha_n: float, beta: float) -> float:
    """α_t = atan(tan α_n / cos β) [rad]."""
    return math.atan(math.tan(alpha_n) / math.cos(beta))


def base_helix_angle(alpha_n: float, beta: float) -> float:
    """β_b = asin(sin β cos α_n) [rad]."""
    return math.asin(math.sin(beta) * math.cos(alpha_n))


def reference_diameter(z: int, m_n: float, beta: float) -> float:
    """d = z m_n / cos β [m]."""
    return z * m_n / math.cos(beta)


def tip_thickness_normal(gear: HelicalGear, d_a: float) -> float:
    """Normal tooth thickness at the tip circle s_an [m] (external gear; backlash-free)."""
    z, mn, beta, an, x = gear.teeth, gear.normal_module, gear.helix_angle, gear.normal_pressure_angle, gear.profile_shift
    at = transverse_pressure_angle(an, beta)
    d = reference_diameter(z, mn, beta)
    db = d * math.cos(at)
    if d_a <= db:
        return float("nan")
    a_at = math.acos(db / d_a)
    s_at = d_a * ((math.pi / 2 + 2 * x * math.tan(an)) / z + inv(at) - inv(a_at))
    beta_a = math.atan(math.tan(beta) * d_a / d)
    return s_at * math.cos(beta_a)


@dataclass(frozen=True)
class PairGeometry:
    """Geometry of one (helix half) mesh. Lengths [m], angles [rad]; 1 = pinion, 2 = gear/ring.

    ``eps_beta`` is the overlap ratio of one helix (face width ``face_width``).
    """

    internal: bool
    z1: int
    z2: int
    normal_module: float
    helix_angle: float
    normal_pressure_angle: float
    alpha_t: float
    alpha_wt: float
    beta_b: float
    d1: float
    d2: float
    db1: float
    db2: float
    da1: float
    da2: float
    df1: float
    df2: float
    dw1: float
    dw2: float
    center_distance: float
    center_distance_zero_backlash: float
    p_bt: float
    p_n: float
    g_alpha: float
    g_f: float
    g_a: float
    face_width: float
    eps_alpha: float
    eps_beta: float
    eps_gamma: float
    ratio: float

    @property
    def rb1(self) -> float:
        return 0.5 * self.db1

    @property
    def rb2(self) -> float:
        return 0.5 * self.db2

    @property
    def lead_length_factor(self) -> float:
        """Axial advance of the contact per unit roll on the base plane: tan β_b [-]."""
        return math.tan(self.beta_b)

    def as_dict(self) -> dict:
        return asdict(self)


def _helical(gear):
    """The helical gear standing for one half of ``gear`` (the left half of a herringbone gear)."""
    halves = getattr(gear, "halves", None)
    return halves[0] if halves else gear


def pair_geometry(pair: GearPair) -> PairGeometry:
    """ISO 21771 geometry of ``pair`` (one helix half for a herringbone pair).

    Raises :class:`ParameterError` when the pair cannot mesh: centre distance below the
    zero-backlash distance (interference), transverse contact ratio below 1, undercut, tip too thin,
    ring tip inside its base circle.
    """
    g1, g2 = _helical(pair.pinion), _helical(pair.gear)
    internal = g2.internal
    z1, z2 = g1.teeth, g2.teeth
    zs2 = -z2 if internal else z2
    mn, beta, an = g1.normal_module, g1.helix_angle, g1.normal_pressure_angle
    at = transverse_pressure_angle(an, beta)
    bb = base_helix_angle(an, beta)
    d1 = reference_diameter(z1, mn, beta)
    ds2 = reference_diameter(zs2, mn, beta)
    db1, dbs2 = d1 * math.cos(at), ds2 * math.cos(at)
    x1, x2 = g1.profile_shift, g2.profile_shift

    # undercut of the pinion (and of an external gear): x ≥ h_aP − z sin²α_t / (2 cos β)
    for idx, g in ((1, g1), (2, g2)):
        if g.internal:
            continue
        x_min = g.addendum_coef - g.teeth * math.sin(at) ** 2 / (2 * math.cos(beta))
        if g.profile_shift < x_min - 1e-9:
            who = "pinion" if idx == 1 else "gear"
            raise ParameterError(f"{who}.profile_shift", g.profile_shift,
                                 f"undercut with {g.teeth} teeth: must be ≥ {x_min:.4f} (or use more teeth)")

    # working pressure angle from the profile shifts (zero backlash) and the operating centre distance
    inv_awt0 = inv(at) + 2 * math.tan(an) * (x1 + x2) / (z1 + zs2)
    if inv_awt0 <= 0:
        raise ParameterError("profile_shift", (x1, x2), "sum too negative: no working pressure angle exists")
    awt0 = inv_inverse(float(inv_awt0))
    a_ref = 0.5 * abs(d1 + ds2)
    a0 = a_ref * math.cos(at) / math.cos(awt0)
    if pair.center_distance is None:
        a, awt = a0, awt0
    else:
        a = pair.center_distance
        if a < a0 * (1 - 1e-9) - 1e-12:
            raise ParameterError("center_distance", a,
                                 f"too small to mesh (tooth interference): must be ≥ {a0:.6f} m for x1 = {x1}, x2 = {x2}")
        c = a_ref * math.cos(at) / a
        awt = math.acos(c)

    da1 = d1 + 2 * mn * (g1.addendum_coef + x1)
    df1 = d1 - 2 * mn * (g1.dedendum_coef - x1)
    das2 = ds2 + 2 * mn * (g2.addendum_coef + x2)  # signed d: for a ring |da2| = |d2| − 2 m_n (h_a + x2)
    dfs2 = ds2 - 2 * mn * (g2.dedendum_coef - x2)
    da2, df2, d2, db2 = abs(das2), abs(dfs2), abs(ds2), abs(dbs2)
    if internal and da2 <= db2:
        raise ParameterError("gear.profile_shift", x2,
                             f"ring tip diameter {da2:.6g} m lies inside its base circle {db2:.6g} m")

    for idx, g, da in ((1, g1, da1), (2, g2, da2)):
        if g.internal:
            continue
        san = tip_thickness_normal(g, da)
        if not (san >= MIN_TIP_THICKNESS_COEF * mn):
            who = "pinion" if idx == 1 else "gear"
            raise ParameterError(f"{who}.profile_shift", g.profile_shift,
                                 f"tip too thin: normal tip thickness {san * 1e3:.3f} mm < "
                                 f"{MIN_TIP_THICKNESS_COEF} m_n = {MIN_TIP_THICKNESS_COEF * mn * 1e3:.3f} mm")

    # path of contact (ISO 21771: g_α = g_f + g_a)
    s1 = 0.5 * math.sqrt(da1**2 - db1**2)
    s2 = 0.5 * math.sqrt(da2**2 - db2**2)
    # approach (gear tip) g_f and recess (pinion tip) g_a, pinion driving
    g_a = s1 - 0.5 * db1 * math.tan(awt)
    g_f = (0.5 * db2 * math.tan(awt) - s2) if internal else (s2 - 0.5 * db2 * math.tan(awt))
    g_alpha = g_a + g_f
    p_bt = math.pi * db1 / z1
    p_n = math.pi * mn
    eps_alpha = g_alpha / p_bt
    b = pair.mesh_face_width
    eps_beta = b * math.sin(beta) / (math.pi * mn)
    if eps_alpha < 1.0:
        raise ParameterError("center_distance" if pair.center_distance is not None else "addendum_coef",
                             pair.center_distance if pair.center_distance is not None else g1.addendum_coef,
                             f"transverse contact ratio ε_α = {eps_alpha:.3f} < 1: the teeth do not mesh continuously")
    if g_f > 0.5 * db1 * math.tan(awt) + 1e-12 * a:
        raise ParameterError("gear.addendum_coef", g2.addendum_coef,
                             "gear tip reaches below the pinion's base circle (involute interference)")
    dw1 = 2 * a / abs(1 + zs2 / z1)
    dw2 = dw1 * z2 / z1
    return PairGeometry(
        internal=internal, z1=z1, z2=z2, normal_module=mn, helix_angle=beta, normal_pressure_angle=an,
        alpha_t=at, alpha_wt=awt, beta_b=bb, d1=d1, d2=d2, db1=db1, db2=db2, da1=da1, da2=da2,
        df1=df1, df2=df2, dw1=dw1, dw2=dw2, center_distance=a, center_distance_zero_backlash=a0,
        p_bt=p_bt, p_n=p_n, g_alpha=g_alpha, g_f=g_f, g_a=g_a, face_width=b, eps_alpha=eps_alpha,
        eps_beta=eps_beta, eps_gamma=eps_alpha + eps_beta, ratio=z2 / z1)


def frequencies(geom: PairGeometry, speed_rpm: float) -> dict:
    """Mesh and shaft frequencies [Hz] for a pinion speed ``speed_rpm`` [1/min] (gear/ring speed relative
    to the carrier, i.e. a fixed-axis train)."""
    f1 = speed_rpm / 60.0
    return {"mesh_frequency_hz": geom.z1 * f1, "f_shaft1_hz": f1, "f_shaft2_hz": f1 * geom.z1 / geom.z2}


def static_forces(geom: PairGeometry, torque_pinion: float, n_halves: int = 1) -> dict:
    """Static tooth forces of the mesh for a pinion torque [N·m], split equally over ``n_halves`` helices.

    Returns per-half tangential F_t (at the working pitch circle), radial F_r, axial F_a and normal F_n
    (along the tooth normal) [N], and the transverse line-of-action force F_bt [N].
    """
    f_bt = abs(torque_pinion) / geom.rb1 / n_halves
    return {
        "F_bt": f_bt,
        "F_t": f_bt * math.cos(geom.alpha_wt),
        "F_r": f_bt * math.sin(geom.alpha_wt),
        "F_a": f_bt * math.tan(geom.beta_b),
        "F_n": f_bt / math.cos(geom.beta_b),
    }


def mesh_frame(geom: PairGeometry, center_direction=(1.0, 0.0), drive_sign: int = 1) -> dict:
    """Unit vectors of the mesh in the global frame (shaft axes along e_z).

    Parameters
    ----------
    center_direction : direction (x, y) from the pinion axis to the gear (ring) axis [-]
    drive_sign : +1 when the pinion drives spinning positively (counter-clockwise about +z), −1 for
        the opposite sense; it selects the loaded flank [-]

    Returns
    -------
    dict with ``e_c`` (centre line, pinion → gear), ``e_t`` (= e_z × e_c), ``e_p`` (pinion axis → pitch
    point: e_c for an external mesh, −e_c for an internal one), ``pitch_point`` (r_w1 e_p, from the
    pinion axis [m]), ``t`` (transverse line of action = direction of the force of the pinion on the
    gear: t = drive_sign cos α_wt (e_z × e_p) + sin α_wt e_p, i.e. along the pinion's surface velocity
    at the pitch point and radially away from the pinion axis) and ``e_z``.
    """
    e_c = np.array([center_direction[0], center_direction[1], 0.0], float)
    e_c /= np.linalg.norm(e_c)
    e_z = np.array([0.0, 0.0, 1.0])
    e_t = np.cross(e_z, e_c)
    e_p = -e_c if geom.internal else e_c
    t = drive_sign * math.cos(geom.alpha_wt) * np.cross(e_z, e_p) + math.sin(geom.alpha_wt) * e_p
    return {"e_c": e_c, "e_t": e_t, "e_p": e_p, "pitch_point": 0.5 * geom.dw1 * e_p, "t": t, "e_z": e_z}


def tooth_normal(geom: PairGeometry, hand: int, center_direction=(1.0, 0.0), drive_sign: int = 1) -> np.ndarray:
    """3D unit tooth normal of a helix half whose *pinion* half has hand ``hand`` (+1 right, −1 left) [-]:
    n = cos β_b t + s sin β_b e_z with s = −hand · drive_sign (``center_direction`` [-], ``drive_sign`` [-]
    as :func:`mesh_frame`).

    A right-hand pinion turning positively (counter-clockwise about +z) pushes the gear towards −z and
    is itself thrust towards +z: its drive flank faces (0, 1, −tan β) at the pitch point on +x. The two
    halves of a herringbone pair (opposite hands) carry opposite axial forces.
    """
    fr = mesh_frame(geom, center_direction, drive_sign)
    s = -hand * drive_sign
    return math.cos(geom.beta_b) * fr["t"] + s * math.sin(geom.beta_b) * fr["e_z"]
