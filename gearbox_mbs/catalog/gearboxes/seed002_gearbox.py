"""Single-stage herringbone gearbox of seeds 002/003 (hot-rolling-mill drive), as a :class:`GearTrain`.

Given by the seed (002 Table 1, 003 table): z1/z2 = 25/32, m_n = 25 mm, β = 26°, α_n = 20°, face width
240 + 250 (gap) + 240 mm; two shafts, four spherical roller bearings (input: one fixed + one floating;
output: two floating); shafts as beams of 100 (input) and 106 (output) elements; housing E = 200 GPa,
ν = 0.285; friction μ = 0.15; output torque 560 kN·m ramped over 0.2 s.

Everything else is chosen here (the seed does not give it) — values and reasons:

* Layout (shared with the housing model): z = shaft axis, input (pinion) axis at x = y = 0, output
  axis at x = a (zero-backlash centre distance, 0.79273 m from ISO 21771 with x1 = x2 = 0), gear
  mid-plane z = 0, bearings at z = ±0.65 m on both shafts (seats ``seat-input-fixed`` z = −0.65,
  ``seat-input-floating`` +0.65, ``seat-output-a`` −0.65, ``seat-output-b`` +0.65).
* Gears: :mod:`gearbox_mbs.catalog.gearboxes.seed002_gears` (x1 = x2 = 0, ISO 53 rack A), gear bore 0.52 m.
* Shafts (steel, the seed's E = 200 GPa, ν = 0.285, ρ = 7850 kg/m³, as the gears): input
  shaft is an integral pinion shaft from z = −1.00 m (coupling to the motor) to +0.75 m; output shaft
  from −0.75 m to +1.105 m (coupling to the mill). Diameters: journals 0.34 m (input) and 0.38 m
  (output) at the bearings, body under and between the gear halves 0.50 m (input; the pinion root
  diameter is 0.633 m) and 0.52 m (output, = gear bore), couplings 0.30 / 0.36 m. They follow the
  usual proportions of mill pinion stands (journal ≈ half the pitch diameter); the nominal torsional
  shear stress 16 T/(π d³) at 560 kN·m is 61 MPa in the 0.36 m output coupling, acceptable for a
  quenched and tempered shaft steel.
  The element counts 100/106 are the seed's; 1.75 m / 100 and 1.855 m / 106 both give 17.5 mm.
* Material damping of the shafts: stiffness-proportional β = 5 µs (ζ = 0.8 % at 500 Hz).
* Bearings (spherical roller, self-aligning: no tilt stiffness; floating bearings carry no axial load —
  seed 002: the output shaft floats, the herringbone gear centres it axially). Two stiffness sets
  (``bearing_stiffness``):

  - ``"nominal"`` (default): radial 3.0·10⁹ N/m (input) and 3.5·10⁹ N/m (output), axial 0.6·10⁹ N/m for the
    fixed input bearing — round orders of magnitude;
  - ``"palmgren"``: the tangent stiffness at the operating load from Palmgren's line-contact law
    δ = 3.84·10⁻⁵ Q^0.9/l^0.8 [mm, N] on each roller–raceway contact, summed over the loaded zone
    (:func:`gearbox_mbs.geometry.roller_bearing.roller_bearing_stiffness`; Harris & Kotzalas, *Rolling Bearing
    Analysis*, 5th ed., 2006, ch. 6–7) for the 230 series, 23068 (input, 340 × 520 × 133 mm) and 23076
    (output, 380 × 560 × 135 mm), at the mean radial bearing load of the 560 kN·m operating point, 690 kN
    (|F| of ``bearing_force.output-a`` in the perfect-gear run). The roller set is our estimate, not catalogue
    data: per row 23 (input) / 24 (output) rollers, effective length 50 mm, contact angle α = 7.2°
    (α = atan(e / 1.5), ISO 281, with e ≈ 0.19 of the 230 series). Result: radial 11.05·10⁹ / 11.48·10⁹ N/m,
    axial 0.325·10⁹ N/m (≈ 2 tan²α k_r). Ring, fit and clearance compliance are left out (they lower both).

  Radial damping 2·10⁵ N·s/m per bearing: c / (2√(k m)) on each shaft's rigid bouncing mode on its two
  bearings is ≈ 5 % of critical (input) and 3.8 % (output) with the nominal stiffness (≈ 2.6 / 2.1 % with
  ``"palmgren"``) — a choice where the lubricant film damping is not computed. Axial damping 10⁵ N·s/m.
* Mesh: 20 slices per half, mesh damping ratio ζ = 0.05 (Kahraman & Singh range 0.03–0.17), friction
  μ = 0.15 (seed), herringbone halves mirror-symmetric (stagger 0), transverse backlash 0.5 mm
  (ISO/AGMA range for m_n = 25 mm, centre distance 0.79 m), ISO 6336-1 mean stiffness per half along
  the tooth normal k_mean = c_γα b / cos²β_b (ISO's c_γα b is transverse; gearbox_mbs.geometry.iso6336).
* Operating point: the seed says 300 rpm input, yet GMF 250 Hz and the output shaft frequency
  7.81 Hz = 250/32; both imply an input speed of 250 Hz / 25 teeth = 10 Hz = 600 rpm. The scenarios
  use 600 rpm (so that the seed's spectral lines appear where it reports them); the speed is a
  scenario parameter (``Scenario.speed_rpm``).
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes import seed002_gears as seed_gears
from gearbox_mbs.errors import check_choice, check_real
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.roller_bearing import roller_bearing_stiffness
from gearbox_mbs.inputs.gears import GearPair, HerringboneGear
from gearbox_mbs.inputs.material import Material
from gearbox_mbs.inputs.train import Bearing, GearOnShaft, GearTrain, Mesh, Shaft, ShaftSegment

BEARING_Z = 0.65
SPEED_RPM = 600.0          # see module docstring (seed: "300 rpm", inconsistent with GMF 250 Hz)
TORQUE_OUT = seed_gears.OUTPUT_TORQUE   # 560 kN·m [N·m]
TORQUE_RAMP = 0.2          # [s]

STEEL = seed_gears.MATERIAL   # E = 200 GPa, ν = 0.285 (seed), ρ = 7850 kg/m³


def gears() -> tuple[HerringboneGear, HerringboneGear]:
    """Pinion and gear of the seed (from :mod:`gearbox_mbs.catalog.gearboxes.seed002_gears`; gear bore 0.52 m)."""
    return seed_gears.pinion(), seed_gears.gear(bore_diameter=0.52)


def center_distance() -> float:
    """Zero-backlash centre distance [m] (ISO 21771)."""
    p, g = gears()
    return pair_geometry(GearPair(p, g)).center_distance


#: mean radial load of each bearing at 560 kN·m [N] (perfect gears), the operating point of the Palmgren set
BEARING_LOAD_N = 6.9e5
#: the assumed roller sets (Z per row, effective length [m], contact angle [°]) of 23068 (input) and 23076
#: (output): our estimate for the 230 series (module docstring)
ROLLERS = {"input": (23, 0.050, 7.2), "output": (24, 0.050, 7.2)}
STIFFNESS_SETS = ("nominal", "palmgren")


#: gear attachments of :func:`with_attachment`: 'node' (each half a rigid body on one shaft node, the halves
#: joined through the shaft), 'face' (RBE2-like over each half's face width, as the seed's FE model attaches
#: them), 'face_hub' ('face' plus the gear bodies as hubs of :data:`HUB_DIAMETERS` joining the halves)
ATTACHMENTS = ("node", "face", "face_hub")
#: hub diameters [m]: the integral pinion's root diameter, and a stated gear body below the gear's root
#: diameter (0.828 m) — validation/gear_attachment.md
HUB_DIAMETERS = {"pinion": 0.633, "gear": 0.80}


def with_attachment(train: GearTrain, kind: str = "node") -> GearTrain:
    """``train`` (the seed gearbox) with both gears attached as ``kind`` (:data:`ATTACHMENTS`)."""
    check_choice("gear_attachment", kind, ATTACHMENTS)
    for g in ("pinion", "gear"):
        train = train.replace_item("gears", g, attachment="node" if kind == "node" else "face",
                                   hub_diameter=HUB_DIAMETERS[g] if kind == "face_hub" else None)
    return train


def bearing_stiffnesses(kind: str = "nominal") -> tuple[float, float, float]:
    """(radial input, radial output, axial of the fixed input bearing) [N/m] of the stiffness set ``kind``."""
    check_choice("bearing_stiffness", kind, STIFFNESS_SETS)
    if kind == "nominal":
        return 3.0e9, 3.5e9, 0.6e9
    b_in = roller_bearing_stiffness(BEARING_LOAD_N, *ROLLERS["input"])
    b_out = roller_bearing_stiffness(BEARING_LOAD_N, *ROLLERS["output"])
    return b_in.radial_n_per_m, b_out.radial_n_per_m, b_in.axial_n_per_m


def gearbox(input_elements: int = 100, output_elements: int = 106, slices_per_half: int = 20,
            friction: float = 0.15, mesh_damping_ratio: float = 0.05, stiffness_shape: str = "smooth",
            shaft_material: Material = STEEL, bearing_scale: float = 1.0, backlash: float = 0.0005,
            shaft_damping_beta: float = 5e-6, bearing_stiffness: str = "nominal",
            axial_stiffness: float | None = None) -> GearTrain:
    """The seed 002/003 gearbox.

    Parameters
    ----------
    input_elements, output_elements : beam elements of the input / output shaft [-] (seed: 100 / 106)
    slices_per_half : mesh slices per helix half [-]
    friction : tooth friction coefficient μ [-] (seed: 0.15)
    mesh_damping_ratio : ζ of the mesh [-]
    stiffness_shape : 'smooth', 'constant' or 'mean' (constant ISO k_mean = c_γα b / cos²β_b)
    shaft_material : shaft material (e.g. a very stiff one for rigid-limit checks)
    bearing_scale : factor on all bearing stiffnesses [-]
    bearing_stiffness : 'nominal' or 'palmgren' — the stiffness set of the module docstring
    axial_stiffness : axial stiffness of the fixed input bearing [N/m] (before ``bearing_scale``); None = the set's
    backlash : transverse backlash [m]
    shaft_damping_beta : stiffness-proportional shaft damping β [s]
    """
    pinion, gear = gears()
    a = center_distance()
    shaft_in = Shaft("input", (0.0, 0.0), (
        ShaftSegment(-1.00, -0.80, 0.30),
        ShaftSegment(-0.80, -0.45, 0.34),
        ShaftSegment(-0.45, 0.45, 0.50),
        ShaftSegment(0.45, 0.75, 0.34),
    ), material=shaft_material, n_elements=input_elements, damping_beta=shaft_damping_beta)
    shaft_out = Shaft("output", (a, 0.0), (
        ShaftSegment(-0.755, -0.45, 0.38),
        ShaftSegment(-0.45, 0.45, 0.52),
        ShaftSegment(0.45, 0.85, 0.38),
        ShaftSegment(0.85, 1.10, 0.36),
    ), material=shaft_material, n_elements=output_elements, damping_beta=shaft_damping_beta)
    ks = bearing_scale
    k_in, k_out, k_ax = bearing_stiffnesses(bearing_stiffness)
    if axial_stiffness is not None:
        k_ax = check_real("axial_stiffness", axial_stiffness, 0.0, 1e13, lo_open=True, unit="N/m")
    br = dict(radial_damping=2e5, self_aligning=True)
    bearings = (
        Bearing("input-fixed", "input", -BEARING_Z, k_in * ks, axial_stiffness=k_ax * ks, axial_damping=1e5,
                kind="fixed", seat="seat-input-fixed", **br),
        Bearing("input-floating", "input", BEARING_Z, k_in * ks, kind="floating", seat="seat-input-floating", **br),
        Bearing("output-a", "output", -BEARING_Z, k_out * ks, kind="floating", seat="seat-output-a", **br),
        Bearing("output-b", "output", BEARING_Z, k_out * ks, kind="floating", seat="seat-output-b", **br),
    )
    mesh = Mesh("pinion-gear", "pinion", "gear", slices_per_half=slices_per_half, damping_ratio=mesh_damping_ratio,
                friction=friction, stagger=0.0, backlash=backlash, stiffness_shape=stiffness_shape)
    return GearTrain(name="seed002", shafts=(shaft_in, shaft_out),
                     gears=(GearOnShaft("pinion", "input", pinion, 0.0), GearOnShaft("gear", "output", gear, 0.0)),
                     bearings=bearings, meshes=(mesh,), drive_shaft="input", load_shaft="output",
                     drive_z=-1.00, load_z=1.10)


def default() -> GearTrain:
    """The seed gearbox with the seed's element counts."""
    return gearbox()
