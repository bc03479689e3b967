"""Herringbone gear pair of the seed 002/003 single-stage gearbox (steel-mill hot-rolling line).

Source: seeds 002 (Table 1) and 003 (parameter table): z1/z2 = 25/32, m_n = 25 mm, β = 26°, α_n = 20°,
face width 240 mm per helix and 250 mm between the helices ("240×2 + 250"), centre distance
"calculated" (standard, x1 = x2 = 0), material E = 200 GPa, ν = 0.285 (the seed gives these for the
housing; we use them for the gears too, with ρ = 7850 kg/m³).

Not given by the seeds and chosen here: profile shifts 0 (the centre distance is the standard one),
ISO 53 basic rack A (h_aP = 1, h_fP = 1.25, ρ_fP = 0.38), solid gear blanks (C_R = 1), hands (left half
of the pinion right-handed), and zero backlash for the mesh itself (bearing play is not modelled).
"""

import math

from gearbox_mbs.inputs.gears import GearPair, HerringboneGear
from gearbox_mbs.inputs.material import SEED002_STEEL

MATERIAL = SEED002_STEEL   # E 200 GPa, ν 0.285 (seed 002), ρ 7850 kg/m³

#: output torque of the seed's load case [N·m] (560 kN·m, ramped over 0.2 s)
OUTPUT_TORQUE = 560e3


def _seed_gear(teeth: int, hand_left: int, bore_diameter: float) -> HerringboneGear:
    """A gear of the seed's pair: m_n 25 mm, β 26°, α_n 20°, 240 mm per helix, 250 mm gap."""
    return HerringboneGear(teeth=teeth, normal_module=0.025, helix_angle=math.radians(26.0), face_width=0.240,
                           gap_width=0.250, hand_left=hand_left, normal_pressure_angle=math.radians(20.0),
                           bore_diameter=bore_diameter, material=MATERIAL)


def pinion(bore_diameter: float = 0.0) -> HerringboneGear:
    """Input pinion, 25 teeth; ``bore_diameter`` [m] (0 = solid)."""
    return _seed_gear(25, 1, bore_diameter)


def gear(bore_diameter: float = 0.0) -> HerringboneGear:
    """Output gear, 32 teeth; ``bore_diameter`` [m] (0 = solid)."""
    return _seed_gear(32, -1, bore_diameter)


def gear_pair() -> GearPair:
    """The pinion–gear mesh, named ``pinion-gear`` in result channels."""
    return GearPair(pinion(), gear(), name="pinion-gear")
