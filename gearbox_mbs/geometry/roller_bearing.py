"""Stiffness of a radially loaded roller bearing from Palmgren's line-contact load–deflection law.

Each roller–raceway contact deflects as (Palmgren; Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed.,
2006, *Essential Concepts of Bearing Technology*, ch. 6 "Contact stress and deformation", line contact)::

    δ = 3.84·10⁻⁵ Q^0.9 / l^0.8        [mm; Q in N, effective roller length l in mm]

A roller touches the inner and the outer raceway: its normal approach is 2δ. With Z rollers per row at
azimuth ψ_j = 2πj/Z, contact angle α, zero clearance and rigid rings, a radial ring displacement δ_r gives
each roller the normal approach δ_r cos α cos ψ_j (> 0 in the loaded zone) and the radial force
F_r = rows · Σ Q_j cos α cos ψ_j (Harris & Kotzalas, ch. 7 "Distribution of internal loading"; for many
rollers Q_max = 4.08 F_r / (rows Z cos α), Stribeck's constant for line contact). The tangent stiffness at
the operating load is K = rows · Σ k_j n_j n_jᵀ with the contact stiffness k_j = dQ/d(approach) =
Q_j / (0.9 · approach_j) and n_j = (cos α cos ψ_j, cos α sin ψ_j, ±sin α): radial k_r = K_xx, axial
k_a = rows Σ k_j sin² α. Ring, housing-bore and shaft-fit compliance and the clearance are left out (they
lower both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from gearbox_mbs.errors import check_int, check_real

#: Palmgren's line-contact constant [mm · N^-0.9 · mm^0.8]
PALMGREN_C = 3.84e-5


def contact_deflection(load_n, length_m: float) -> np.ndarray:
    """Deflection δ [m] of one roller–raceway line contact under normal load ``load_n`` [N] (≥ 0), effective
    roller length ``length_m`` [m] (Palmgren)."""
    return 1e-3 * PALMGREN_C * np.maximum(np.asarray(load_n, float), 0.0) ** 0.9 / (1e3 * length_m) ** 0.8


@dataclass(frozen=True)
class BearingStiffness:
    """Tangent stiffness of a loaded roller bearing at one radial load.

    radial_n_per_m, axial_n_per_m : k_r, k_a [N/m]; radial_deflection_m : δ_r [m]; max_roller_load_n :
    Q_max [N]; stribeck : Q_max · rows · Z · cos α / F_r [-] (4.08 for many rollers, line contact)
    """

    radial_n_per_m: float
    axial_n_per_m: float
    radial_deflection_m: float
    max_roller_load_n: float
    stribeck: float


def roller_bearing_stiffness(radial_load_n: float, rollers_per_row: int, roller_length_m: float,
                             contact_angle_deg: float, rows: int = 2) -> BearingStiffness:
    """Tangent radial and axial stiffness of a roller bearing under a radial load (module docstring).

    Parameters
    ----------
    radial_load_n : F_r [N]; rollers_per_row : Z [-]; roller_length_m : effective length l [m]
    contact_angle_deg : α [°] (0 for a cylindrical roller bearing: no axial stiffness); rows : 1 or 2 [-]
    """
    fr = check_real("radial_load_n", radial_load_n, 0.0, 1e9, lo_open=True, unit="N")
    z = check_int("rollers_per_row", rollers_per_row, 6, 200)
    length = check_real("roller_length_m", roller_length_m, 0.0, 1.0, lo_open=True, unit="m")
    alpha = math.radians(check_real("contact_angle_deg", contact_angle_deg, 0.0, 45.0, unit="°"))
    rows = check_int("rows", rows, 1, 2)
    psi = 2.0 * math.pi * np.arange(z) / z
    c = 2.0 * float(contact_deflection(1.0, length))      # approach of a roller (two contacts) at Q = 1 N [m]
    proj = math.cos(alpha) * np.cos(psi)

    def loads(dr):
        a = dr * proj
        return np.where(a > 0.0, (np.maximum(a, 0.0) / c) ** (1.0 / 0.9), 0.0), a

    dr = brentq(lambda d: rows * float(np.sum(loads(d)[0] * proj)) - fr, 1e-12, 1.0, xtol=1e-15, rtol=1e-12)
    q, a = loads(dr)
    k = np.where(q > 0.0, q / (0.9 * np.where(a > 0.0, a, 1.0)), 0.0)
    kr = rows * float(np.sum(k * proj ** 2))
    ka = rows * float(np.sum(k)) * math.sin(alpha) ** 2
    return BearingStiffness(kr, ka, float(dr), float(q.max()), float(q.max()) * rows * z * math.cos(alpha) / fr)
