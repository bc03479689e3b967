"""The seed 002/003 error set-up as deviations of the seed gearbox's mesh: the one definition used by the
bundled scenarios, the study (:mod:`gearbox_mbs.workflows.study`) and the sweep adapter
(:func:`gearbox_mbs.workflows.sweep_runners.standard_deviations`)."""

from __future__ import annotations

import math

from gearbox_mbs.errors import check_choice
from gearbox_mbs.geometry.deviations import HalfDeviation, modification_deviations
from gearbox_mbs.geometry.tooth_modifications import symmetric_modifications

#: the seed 002/003 error set-up, chosen once (the seed names neither the gear nor the plane):
#: the tilted / eccentric half is the LEFT half of the OUTPUT gear, the tilt lies in the plane of action and
#: turns with the gear (a half mounted askew wobbles once per revolution — the 7.81 Hz = 250/32 Hz line);
#: the crowning is on both halves of the pinion (the gap adds both gears' crowning, so one gear carrying all of
#: it is equivalent), 0.02 mm at the face ends, acting on both flanks.
SEED_DEVIATIONS = dict(tilt_gear="gear", tilt_half="L", tilt_plane="in", tilt_rotating=True,
                       eccentric_gear="gear", eccentric_half="L", eccentricity_phase_deg=0.0,
                       crowning_gear="pinion")
TILT_DEG = 0.03           # seed 002 §4.1 [°]
ECCENTRICITY_M = 0.2e-3   # seed 002 §4.2 [m]
CROWNING_M = 0.02e-3      # seed 002 §5.1 [m]


def tilt_deviation(tilt_deg: float = TILT_DEG, gear: str = SEED_DEVIATIONS["tilt_gear"],
                   half: str = SEED_DEVIATIONS["tilt_half"], plane: str = SEED_DEVIATIONS["tilt_plane"],
                   rotating: bool = SEED_DEVIATIONS["tilt_rotating"]):
    """The tilted half: ``tilt_deg`` [°] in (``plane`` = "in") or out of ("out") the plane of action,
    turning with its gear (``rotating``) or fixed in space."""
    check_choice("tilt_plane", plane, ("in", "out"))
    key = "tilt_in_plane" if plane == "in" else "tilt_out_of_plane"
    return HalfDeviation(gear=gear, half=half, tilt_rotating=bool(rotating), **{key: math.radians(tilt_deg)})


def eccentricity_deviation(eccentricity_m: float = ECCENTRICITY_M, gear: str = SEED_DEVIATIONS["eccentric_gear"],
                           half: str = SEED_DEVIATIONS["eccentric_half"],
                           phase_deg: float = SEED_DEVIATIONS["eccentricity_phase_deg"]):
    """The eccentric half: offset ``eccentricity_m`` [m] turning with its shaft, at ``phase_deg`` [°]."""
    return HalfDeviation(gear=gear, half=half, eccentricity=eccentricity_m,
                         eccentricity_phase=math.radians(phase_deg))


def crowning_deviations(crowning_m: float = CROWNING_M, gear: str = SEED_DEVIATIONS["crowning_gear"]) -> tuple:
    """Lead crowning ``crowning_m`` [m] (gap at the face ends) on both halves (L, R) of ``gear``."""
    return tuple(HalfDeviation(gear=gear, half=h, crowning=crowning_m) for h in ("L", "R"))


#: long linear tip relief, both gears, transverse [m]: the loaded-STE optimum at the seed load
#: (validation/tooth_modifications_dynamics.md)
TIP_RELIEF_M = 0.23e-3


def tip_relief_deviations(tip_relief_m: float = TIP_RELIEF_M, gears=("pinion", "gear"), shape: str = "linear") -> tuple:
    """Long tip relief ``tip_relief_m`` [m] (transverse) on the drive flanks of both halves of every gear in
    ``gears`` (``shape``: 'linear' or 'parabolic', :mod:`gearbox_mbs.geometry.tooth_modifications`)."""
    return modification_deviations(symmetric_modifications(gears=gears, tip_relief=tip_relief_m,
                                                           tip_relief_shape=shape))
