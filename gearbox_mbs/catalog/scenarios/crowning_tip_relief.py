"""Lead crowning 0.02 mm and the 0.03° axis tilt (as crowning_tilt) with long tip relief on both gears.

The tip relief is linear, from the single-pair contact boundary to the tip, 0.23 mm (transverse) on the drive
flanks of both halves of the pinion and the gear: the relief whose loaded STE at the seed load has the smallest
mesh-frequency harmonic (validation/tooth_modifications_dynamics.md). Everything else is crowning_tilt.

Usage::

    gearbox-mbs run crowning_tip_relief [--level coarse] [--out crowning_tip_relief.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.catalog.scenarios.tilt_0p03deg import MESH, TILT_DEG, tilt_deviation
from gearbox_mbs.catalog.gearboxes.seed002_deviations import CROWNING_M, TIP_RELIEF_M, crowning_deviations, tip_relief_deviations

__all__ = ["gearbox", "scenario"]

gearbox = baseline.gearbox


def scenario(level: str = "coarse", crowning_m: float = CROWNING_M, tilt_deg: float = TILT_DEG,
             tip_relief_m: float = TIP_RELIEF_M):
    """Baseline operating point with the tilted half (``tilt_deg`` [°]), crowned teeth (``crowning_m`` [m] at
    the face ends) and long tip relief ``tip_relief_m`` [m] on both gears."""
    sc = baseline.scenario(level)
    return sc.with_(name="crowning_tip_relief" + ("-test" if level == "test" else ""),
                    deviations={MESH: (tilt_deviation(tilt_deg),) + crowning_deviations(crowning_m)
                                + tip_relief_deviations(tip_relief_m)})
