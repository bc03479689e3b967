"""The one isotropic linear-elastic material of the package: gears, shafts and the housing (SI)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import check_real


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material.

    Parameters
    ----------
    youngs_modulus : Young's modulus E [Pa]
    poisson_ratio : Poisson's ratio ν [-]
    density : mass density ρ [kg/m³]
    name : label only
    """

    youngs_modulus: float = 206e9
    poisson_ratio: float = 0.3
    density: float = 7850.0
    name: str = "steel"

    def __post_init__(self):
        check_real("youngs_modulus", self.youngs_modulus, 1e6, 1e13, unit="Pa")
        check_real("poisson_ratio", self.poisson_ratio, 0.0, 0.5, hi_open=True)
        check_real("density", self.density, 1.0, 1e5, unit="kg/m³")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    def elasticity(self) -> np.ndarray:
        """6×6 isotropic elasticity matrix D [Pa] (Voigt order xx, yy, zz, yz, xz, xy; engineering shear strains)."""
        E, nu = self.youngs_modulus, self.poisson_ratio
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E / (2 * (1 + nu))
        D = np.zeros((6, 6))
        D[:3, :3] = lam
        D[np.arange(3), np.arange(3)] += 2 * mu
        D[np.arange(3, 6), np.arange(3, 6)] = mu
        return D


#: steel of ISO 6336 (E 206 GPa, ν 0.3, ρ 7850 kg/m³)
STEEL = Material()
#: the steel of seed 002 (E 200 GPa, ν 0.285; ρ of steel): its gears, shafts and housing
SEED002_STEEL = Material(youngs_modulus=200e9, poisson_ratio=0.285, density=7850.0, name="steel (seed 002)")
