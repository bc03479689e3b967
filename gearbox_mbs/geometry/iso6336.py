"""Mesh stiffness after ISO 6336-1:2019, method B (clause 9), pure Python.

Values are in the ISO unit N/(mm·µm) (force per face width per deflection) and named so; the mean
mesh stiffness of a helix is returned in N/m.

ISO's c′ and c_γ relate the transverse load F_bt to the deflection along the transverse line of action
(they enter K_v with the transverse reduced mass and K_Hβ with F_t/b). A spring along the 3-D tooth
normal n = cos β_b t ± sin β_b e_z sees F_n = F_bt / cos β_b and δ_n = δ_t cos β_b, so it needs
k_n = c_γα b / cos²β_b to give ISO's transverse stiffness c_γα b. ``k_mean`` is that normal value (what
the slice springs of the mesh element use); ``k_mean_transverse`` = c_γα b.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from gearbox_mbs.errors import check_real
from gearbox_mbs.geometry.involute import PairGeometry, pair_geometry
from gearbox_mbs.inputs.gears import GearPair, as_helical

#: coefficients C1…C9 of the q′ series (ISO 6336-1:2019, Table 9)
Q_SERIES = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)

#: theoretical correction factor C_M (ISO 6336-1, 9.3.3)
C_M = 0.8


@dataclass(frozen=True)
class MeshStiffnessISO:
    """ISO 6336-1 method B stiffness of one mesh. Stiffnesses per unit face width in N/(mm·µm).

    ``k_mean`` is the mean mesh stiffness of *one helix* along the tooth normal, c_γα b / cos²β_b [N/m];
    ``k_mean_transverse`` = c_γα b [N/m] (ISO's transverse definition); ``k_mean_total`` the normal value
    of the whole pair (both helices of a herringbone pair) [N/m].
    """

    q_prime: float
    c_prime_th: float
    C_M: float
    C_R: float
    C_B: float
    load_factor: float
    c_prime: float
    c_gamma_alpha: float
    c_gamma_beta: float
    k_mean: float
    k_mean_transverse: float
    k_mean_total: float
    zn1: float
    zn2: float

    def as_dict(self) -> dict:
        return asdict(self)


def q_prime(zn1: float, zn2: float, x1: float, x2: float) -> float:
    """Minimum flexibility of a tooth pair q′ [mm·µm/N] (ISO 6336-1, eq. 96); zn2 = inf for internal gears."""
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = Q_SERIES
    inv2 = 0.0 if math.isinf(zn2) else 1.0 / zn2
    return (c1 + c2 / zn1 + c3 * inv2 + c4 * x1 + c5 * x1 / zn1 + c6 * x2 + c7 * x2 * inv2
            + c8 * x1**2 + c9 * x2**2)


def basic_rack_factor(dedendum_coef: float, alpha_n: float) -> float:
    """C_B = [1 + 0.5 (1.2 − h_fP/m_n)] [1 − 0.02 (20° − α_n)] (ISO 6336-1, eq. 100)."""
    return (1.0 + 0.5 * (1.2 - dedendum_coef)) * (1.0 - 0.02 * (20.0 - math.degrees(alpha_n)))


def iso6336_stiffness(pair: GearPair, torque: float | None = None, geometry: PairGeometry | None = None,
                      application_factor: float = 1.0) -> MeshStiffnessISO:
    """ISO 6336-1 method B single stiffness c′ and mesh stiffness c_γα, c_γβ of ``pair``.

    Parameters
    ----------
    pair : the mesh (a herringbone pair is evaluated per helix; b = both helices in the load check)
    torque : pinion torque [N·m] for the low-load correction (c′ × (F_t K_A / b)/100 N/mm when below
        100 N/mm); ``None`` = no correction
    geometry : precomputed :func:`pair_geometry` (optional)
    application_factor : K_A [-]
    """
    geom = geometry or pair_geometry(pair)
    g1, g2 = as_helical(pair.pinion), as_helical(pair.gear)
    cb = math.cos(geom.beta_b) ** 2 * math.cos(geom.helix_angle)
    zn1 = g1.teeth / cb
    zn2 = math.inf if g2.internal else g2.teeth / cb
    q = q_prime(zn1, zn2, g1.profile_shift, g2.profile_shift)  # internal: z_n2 = ∞ (ISO 6336-1, 9.3.2)
    c_th = 1.0 / q
    c_r = 1.0  # gear blank factor C_R (ISO 6336-1, eq. 99): solid disc blanks
    c_b = 0.5 * (basic_rack_factor(g1.dedendum_coef, geom.normal_pressure_angle)
                 + basic_rack_factor(g2.dedendum_coef, geom.normal_pressure_angle))
    n_helix = 2 if pair.is_herringbone else 1
    b_mm = geom.face_width * 1e3
    load = 1.0
    if torque is not None:
        check_real("torque", torque, 0.0, 1e9, unit="N·m")
        check_real("application_factor", application_factor, 1.0, 5.0)
        ft = 2000.0 * torque / (geom.d1 * 1e3)  # N (ISO: F_t = 2000 T1 / d1 with T in N·m, d in mm)
        w = ft * application_factor / (n_helix * b_mm)  # N/mm
        if w < 100.0:
            load = w / 100.0
    c_prime = c_th * C_M * c_r * c_b * math.cos(geom.helix_angle) * load
    c_ga = c_prime * (0.75 * geom.eps_alpha + 0.25)
    c_gb = 0.85 * c_ga
    k_t = c_ga * b_mm * 1e6  # N/(mm·µm) · mm = N/µm → N/m
    k_n = k_t / math.cos(geom.beta_b) ** 2
    return MeshStiffnessISO(q_prime=q, c_prime_th=c_th, C_M=C_M, C_R=c_r, C_B=c_b, load_factor=load,
                            c_prime=c_prime, c_gamma_alpha=c_ga, c_gamma_beta=c_gb, k_mean=k_n,
                            k_mean_transverse=k_t, k_mean_total=n_helix * k_n, zn1=zn1, zn2=zn2)
