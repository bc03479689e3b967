"""Seed 001 five-gear parallel-shaft herringbone power split: G3 (input) → G2 / G4 (idlers) → G1 / G5 (outputs).

Source: seed 001, "Comprehensive Dynamic Investigation of Internal Excitations in Multi-Parallel Shaft
Herringbone Gear Power Split Transmission Systems", table "Structural Parameters": teeth G1, G5 = 105,
G2, G4 = 197, G3 = 32; normal module 7 mm; helix angle 29.958°; normal pressure angle 20°; backlash
0.47 mm; inner (bore) diameters 190 / 150 / 100 mm; face width 120 mm (of one helix, see below); groove
width 80 mm. Operating point (text): input speed 3000 r/min and input torque 3183 N·m on G3.

What the seed gives is used as given. What it leaves open is chosen here and documented (the consequences
are in ``validation/seed001_power_split.md``):

* Face width: 120 mm *per helix* (total gear width 2 × 120 + 80 = 320 mm). The seed's single
  "face width" column is read this way because its groove column is separate.
* Standard gears: no profile shift, ISO 53 rack A (h_aP = 1, h_fP = 1.25, ρ_fP = 0.38), steel
  (E = 206 GPa, ν = 0.3, ρ = 7850 kg/m³). Centre distances at the zero-backlash value:
  a(G2–G3) = a(G3–G4) = 925.10 mm, a(G1–G2) = a(G4–G5) = 1220.00 mm. The backlash 0.47 mm is the
  transverse circumferential backlash j_t of every mesh (tooth thinning, not a centre-distance increase).
* Hands: G3 left half right-hand (hand_left = +1), G2 and G4 left-hand, G1 and G5 right-hand (each mesh
  opposite hands); herringbone apices aligned (no stagger between the halves).
* Layout (the seed shows no drawing): G3 at the origin, G2 at (−a₂₃, 0), G4 at (+a₂₃, 0), G1 straight
  below G2 at (−a₂₃, −a₁₂). G5 is placed by *point symmetry* about the G3 axis, at (+a₂₃, +a₁₂)
  (``layout='point'``, default): a 180° rotation maps the train onto itself *with the same sense of
  rotation*, so both power paths are dynamically identical. A mirror layout (``layout='mirror'``, G5
  at (+a₂₃, −a₁₂), both outputs below) looks symmetric but is not: mirroring reverses the sense of
  rotation, so the lines of action on G4 lean the other way than on G2 and the idler bearing loads
  differ between the two paths (see the validation note).
* Rotation: G3 counter-clockwise (about +z), G2 and G4 clockwise, G1 and G5 counter-clockwise. The
  input torque enters G3 at its left end (left half); the output shafts leave G1 and G5 at their right
  end (right halves); z is the shaft axis, y vertical.
* Outputs: each output shaft is a torsional spring to a load turning at constant nominal speed
  (a speed-controlled brake): a solid steel shaft of the G1 bore (190 mm) and 1.0 m length,
  k = G J / L = 1.01e7 N·m/rad. Its share of the input torque is *not* prescribed: the split follows
  from the stiffness of the two paths (equal for the point-symmetric layout).
* Bearings (one per helix half, at the half centre): radial stiffness 1.0e9 N/m (G3), 1.5e9 N/m
  (G2, G4), 2.0e9 N/m (G1, G5) per bearing, typical of cylindrical roller bearings for 100–190 mm
  bores. Axial location: the idlers G2 and G4 are located by their left bearing (5e8 N/m); G3, G1 and
  G5 float axially (standard herringbone practice: only one member of a mesh is located, the other
  centres itself between the helices). ``located='all'`` locates every gear at its left bearing.
* Masses and inertias: solid steel discs of the reference diameter over each helix (the shafts fill the
  bores) plus the groove section at the root diameter: G3 128 kg, G1/G5 1.41 t, G2/G4 4.97 t (a webbed
  wheel would be lighter; the seed gives no masses).
  The groove section joining the halves is a solid section of the root diameter over b + groove.
* Mesh stiffness: thin-slice model (:mod:`gearbox_mbs.geometry.slices`, 'smooth' shape) with the mean of
  each half = ISO 6336-1 method B c_γα · b, including the ISO low-load correction for the transmitted
  torque (≈ 51 N/mm per helix, below 100 N/mm: factor ≈ 0.51). Damping: ζ = 0.05 per mesh,
  0.02 bearings, 0.02 groove, 0.2 load shafts.
"""

from __future__ import annotations

import math

from gearbox_mbs.errors import check_choice, check_real
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.inputs.gears import GearPair, HerringboneGear
from gearbox_mbs.inputs.material import STEEL
from gearbox_mbs.inputs.train import Bearing, GearOnShaft, GearTrain, Mesh, Shaft, ShaftSegment
from gearbox_mbs.reduced.power_split import LumpedGear, LumpedMesh, PowerSplitModel

#: seed table: name → (teeth, bore diameter [m])
TEETH_BORE = {"G1": (105, 0.190), "G2": (197, 0.150), "G3": (32, 0.100), "G4": (197, 0.150), "G5": (105, 0.190)}
NORMAL_MODULE = 7e-3                      #: [m]
HELIX_ANGLE = math.radians(29.958)        #: [rad]
PRESSURE_ANGLE = math.radians(20.0)       #: [rad]
BACKLASH = 0.47e-3                        #: transverse circumferential backlash j_t [m]
FACE_WIDTH = 0.120                        #: per helix [m]
GROOVE_WIDTH = 0.080                      #: [m]
INPUT_SPEED_RPM = 3000.0                  #: on G3 [1/min]
INPUT_TORQUE = 3183.0                     #: on G3 [N·m]

#: chosen (not in the seed): bearing radial stiffness per bearing [N/m]
BEARING_RADIAL = {"G1": 2.0e9, "G2": 1.5e9, "G3": 1.0e9, "G4": 1.5e9, "G5": 2.0e9}
BEARING_AXIAL_LOCATED = 5.0e8             #: [N/m] at the locating (left) bearing
LOAD_SHAFT_DIAMETER = 0.190               #: [m]
LOAD_SHAFT_LENGTH = 1.0                   #: [m]
#: the seed's pair names (channels) → (pinion = smaller gear, gear, driver, driven)
PAIRS = {"G2-G3": ("G3", "G2", "G3", "G2"), "G3-G4": ("G3", "G4", "G3", "G4"),
         "G1-G2": ("G1", "G2", "G2", "G1"), "G4-G5": ("G5", "G4", "G4", "G5")}
SPIN = {"G1": 1, "G2": -1, "G3": 1, "G4": -1, "G5": 1}
HAND_LEFT = {"G1": 1, "G2": -1, "G3": 1, "G4": -1, "G5": 1}


def gears() -> dict[str, HerringboneGear]:
    """The five herringbone gears of the seed's table."""
    return {name: HerringboneGear(teeth=z, normal_module=NORMAL_MODULE, helix_angle=HELIX_ANGLE,
                                  face_width=FACE_WIDTH, gap_width=GROOVE_WIDTH, hand_left=HAND_LEFT[name],
                                  normal_pressure_angle=PRESSURE_ANGLE, bore_diameter=bore, material=STEEL)
            for name, (z, bore) in TEETH_BORE.items()}


def pairs() -> dict[str, GearPair]:
    """The four meshes (pinion = the smaller gear), zero-backlash centre distance, j_t = 0.47 mm."""
    g = gears()
    return {name: GearPair(pinion=g[p], gear=g[w], backlash=BACKLASH, name=name)
            for name, (p, w, _, _) in PAIRS.items()}


def pinion_torques(input_torque: float = INPUT_TORQUE) -> dict[str, float]:
    """Static pinion torque of each pair for an equal split [N·m] (ISO low-load correction)."""
    t3 = 0.5 * input_torque
    z = {k: v[0] for k, v in TEETH_BORE.items()}
    return {"G2-G3": t3, "G3-G4": t3, "G1-G2": t3 * z["G1"] / z["G3"], "G4-G5": t3 * z["G5"] / z["G3"]}


def layout(layout: str = "point") -> dict[str, tuple[float, float]]:
    """Axis positions (x, y) [m]: 'point' (point-symmetric about G3, default) or 'mirror' (x → −x)."""
    if layout not in ("point", "mirror"):
        raise ValueError(f"layout = {layout!r} is invalid: must be 'point' or 'mirror'")
    pr = pairs()
    a23 = pair_geometry(pr["G2-G3"]).center_distance
    a12 = pair_geometry(pr["G1-G2"]).center_distance
    g5 = (a23, a12) if layout == "point" else (a23, -a12)
    return {"G1": (-a23, -a12), "G2": (-a23, 0.0), "G3": (0.0, 0.0), "G4": (a23, 0.0), "G5": g5}


def load_shaft_stiffness() -> float:
    """G J / L of the output shaft [N·m/rad]."""
    j = math.pi * LOAD_SHAFT_DIAMETER**4 / 32.0
    return STEEL.shear_modulus * j / LOAD_SHAFT_LENGTH


def lumped_model(*, layout_kind: str = "point", located: str = "idlers", input_side: str = "L",
                 output_side: str = "R", eccentricity: dict | None = None, gravity: float = 0.0,
                 stiffness: str = "slices", n_slices: int = 20, backlash: bool = True,
                 input_torque: float = INPUT_TORQUE, input_speed_rpm: float = INPUT_SPEED_RPM,
                 mesh_damping_ratio: float = 0.05, stagger: float = 0.0) -> PowerSplitModel:
    """The seed 001 train as a :class:`~gearbox_mbs.reduced.power_split.PowerSplitModel`.

    Parameters
    ----------
    layout_kind : 'point' (default) or 'mirror', see :func:`layout`
    located : 'idlers' (G2, G4 axially located, others floating; default) or 'all'
    input_side, output_side : half receiving the input torque / carrying the output shaft ('L', 'R', 'both')
    eccentricity : gear name → (eccentricity [m], phase [rad]); default none (perfect gears)
    gravity : gravitational acceleration along −y [m/s²] (0 = off, 9.81 = shafts horizontal)
    stiffness, n_slices, backlash, mesh_damping_ratio : see :class:`PowerSplitModel`
    input_torque : [N·m]; input_speed_rpm : [1/min]
    stagger : right-half mesh-phase offset of every mesh [cycles]
    """
    if located not in ("idlers", "all"):
        raise ValueError(f"located = {located!r} is invalid: must be 'idlers' or 'all'")
    g, pos, ecc = gears(), layout(layout_kind), dict(eccentricity or {})
    k_load = load_shaft_stiffness()
    lg = []
    for name in ("G1", "G2", "G3", "G4", "G5"):
        ax = (BEARING_AXIAL_LOCATED, 0.0) if (located == "all" or name in ("G2", "G4")) else (0.0, 0.0)
        e, ph = ecc.get(name, (0.0, 0.0))
        lg.append(LumpedGear(
            name=name, gear=g[name], position=pos[name], spin_sign=SPIN[name],
            bearing_radial_stiffness=BEARING_RADIAL[name], bearing_axial_stiffness=ax,
            torque=input_torque if name == "G3" else 0.0, torque_side=input_side,
            load_stiffness=k_load if name in ("G1", "G5") else 0.0, load_side=output_side,
            eccentricity=e, eccentricity_phase=ph))
    pr, tq = pairs(), pinion_torques(input_torque)
    meshes = []
    for name, (_, _, drv, dvn) in PAIRS.items():
        # the model's gears are built from the same table, so the pair's gear objects match
        p = pr[name]
        meshes.append(LumpedMesh(pair=p, driver=drv, driven=dvn, pinion_torque=tq[name], stagger=stagger))
    return PowerSplitModel(gears=tuple(lg), meshes=tuple(meshes), input_gear="G3", input_speed_rpm=input_speed_rpm,
                           mesh_damping_ratio=mesh_damping_ratio, gravity=(0.0, -gravity), stiffness=stiffness,
                           n_slices=n_slices, backlash=backlash)


# ----------------------------------------------------------------------------- seed's published tables
#: seed table "Time-Varying Mesh Stiffness": pair → (average [N/m], fluctuation range [N/m])
SEED_STIFFNESS = {"G1-G2": (8.5e8, 1.2e8), "G2-G3": (9.1e8, 1.5e8), "G3-G4": (9.1e8, 1.5e8), "G4-G5": (8.5e8, 1.2e8)}
#: seed table "DTE": (pair, half) → fluctuation amplitude [m]; total range 6.49 µm for all
SEED_DTE = {("G1-G2", "L"): 0.32e-6, ("G1-G2", "R"): 0.33e-6, ("G2-G3", "L"): 0.94e-6, ("G2-G3", "R"): 0.92e-6,
            ("G3-G4", "L"): 0.47e-6, ("G3-G4", "R"): 1.60e-6, ("G4-G5", "L"): 0.95e-6, ("G4-G5", "R"): 0.96e-6}
SEED_DTE_RANGE = 6.49e-6
#: seed table "Meshing force": (pair, half) → (fluctuation amplitude [N], peak [N]); average 7298 N for all
SEED_MESH_FORCE = {("G1-G2", "L"): (478, 7776), ("G1-G2", "R"): (458, 7756), ("G2-G3", "L"): (1371, 8669),
                   ("G2-G3", "R"): (1377, 8675), ("G3-G4", "L"): (1403, 8701), ("G3-G4", "R"): (1296, 8594),
                   ("G4-G5", "L"): (455, 7753), ("G4-G5", "R"): (460, 7758)}
SEED_MEAN_MESH_FORCE = 7298.0
SEED_STATIC_NORMAL_FORCE = 6677.0
#: seed table "centre trajectory": (gear, half) → max radial displacement [m]
SEED_CENTRE = {("G1", "L"): 0.8e-6, ("G1", "R"): 0.6e-6, ("G2", "L"): 0.5e-6, ("G2", "R"): 0.5e-6,
               ("G3", "L"): 1.2e-6, ("G3", "R"): 1.1e-6, ("G4", "L"): 0.5e-6, ("G4", "R"): 0.5e-6,
               ("G5", "L"): 0.6e-6, ("G5", "R"): 0.8e-6}
#: seed table "Mean radial bearing forces": (gear, side) → total mean radial force [N]
SEED_BEARING = {("G1", "L"): 10825, ("G1", "R"): 16825, ("G2", "L"): 10950, ("G2", "R"): 11150,
                ("G3", "L"): 700, ("G3", "R"): 700, ("G4", "L"): 35775, ("G4", "R"): 35575,
                ("G5", "L"): 2170, ("G5", "R"): 3625}
SEED_KV_RANGE = (1.05, 1.18)
SEED_GAMMA_RANGE = (0.07, 0.21)


# ----------------------------------------------------------------------------- the train for the Exudyn core
#: axial layout of every shaft (gear mid-plane at z = 0; total gear width 2 b + groove = 0.32 m)
BEARING_Z = 0.26            #: bearings at z = ±0.26 m, 0.1 m outboard of the gear faces [m]
SHAFT_HALF_LENGTH = 0.30    #: shaft ends at ±0.30 m ...
COUPLING_LENGTH = 0.30      #: ... plus 0.30 m of coupling end on the input (left) and output (right) side [m]
#: drive / load shafts of the Exudyn model (the load torque is split equally between G1 and G5)
DRIVE_SHAFT, LOAD_SHAFTS = "G3", ("G1", "G5")


def gearbox(layout_kind: str = "point", slices_per_half: int = 20, mesh_damping_ratio: float = 0.05,
            n_elements: int = 24, stiffness_shape: str = "smooth", load_shaft=LOAD_SHAFTS,
            gear_body: str = "root", bearing_z: float = BEARING_Z, material=None, low_load: bool = True,
            coupling: str = "end", drive_coupling_stiffness: float | None = None):
    """The seed 001 train as a :class:`gearbox_mbs.inputs.train.GearTrain` for the Exudyn core.

    Same gears, layout, bearing stiffnesses and axial location as :func:`lumped_model`. Shafts (steel,
    diameter = gear bore, the seed's "inner diameter"): idlers from −0.30 to +0.30 m; G3 from −0.60 m
    (input coupling, left) to +0.30 m; G1 and G5 from −0.30 to +0.60 m (output coupling, right). Under the
    gear (z = ±0.16 m, 2 b + groove) the section is the solid *root* diameter (``gear_body='root'``): the
    gear body and the shaft in its bore act together, as in :meth:`LumpedGear.groove`; the halves then
    weigh what :attr:`LumpedGear.half_mass` says (annulus root → reference + the root cylinder on the
    beam) and the torsion between them is the lumped groove's. ``gear_body='bore'`` keeps the bore
    diameter under the gear (halves joined by the bare shaft only: G3 33× softer in torsion between its
    halves). Bearings at z = ±``bearing_z`` (default ±0.26 m, outboard of the gear; the lumped model's
    are at the half centres, ±0.10 m: same statics for equal half loads). Bearing damping as the lumped
    model's (ζ = 0.02 on the half mass). Drive (the core's speed control) on G3 and loads on G1 and G5,
    half of the scenario torque each (``load_shaft`` a single name loads one path only). Where they act
    (``coupling``):

    * ``'end'`` (default) — drive at the left end of the G3 shaft (z = −0.30 m), loads at the right ends
      of G1 and G5 (+0.30 m). The 0.14 m of 100 mm shaft between the drive node and the gear body
      (5.5e6 N·m/rad, 5 % of G3's mesh stiffness against torsion) isolate G3 from the controller at
      1600 Hz, as the lumped model's constant input torque does;
    * ``'half'`` — at the half centres (drive on the G3 left half, loads on the right halves of G1, G5).
      The controller's derivative gain (≈ 1.9e4 N·m·s/rad) then acts on G3 itself and damps its
      1.1 kHz torsional mode (ζ ≈ 0.9): the G3 mesh-force fluctuation halves;
    * ``'shaft'`` — at the coupling ends (z = −0.60 m on G3, +0.60 m on G1, G5): the 0.44 m of 100 mm
      G3 shaft (1.8e6 N·m/rad) and the train inertia (107 kg·m² referred to G3) form a ≈ 14 Hz lightly
      damped mode in series with the 20 Hz controller, whose start-up transient takes ≫ 0.1 s to decay.

    ``drive_coupling_stiffness`` [N·m/rad] replaces the diameter of the G3 shaft between its left end
    and the gear body by the one giving that torsional stiffness (for the rigid-shaft limit, where the
    stiffened steel would tie the controller to G3 again).

    Mesh stiffness: the core evaluates ISO 6336-1 with the *driver* as pinion and without the low-load
    correction; ``low_load=True`` sets ``stiffness_scale`` so that every half mesh has the lumped model's
    mean (ISO with the smaller gear as pinion and the low-load factor ≈ 0.51 of :func:`pinion_torques`).
    Mesh damping: ``damping_ratio`` is scaled per mesh so that c_m = 2 ζ √(k m_e) / cos β_b uses the
    equivalent mass of the *whole* half (lumped definition), not only of the core's rigid half body.

    Parameters
    ----------
    layout_kind : 'point' or 'mirror' (:func:`layout`)
    slices_per_half, mesh_damping_ratio, stiffness_shape : per mesh (:class:`~gearbox_mbs.inputs.train.Mesh`)
    n_elements : beam elements per shaft [-]
    load_shaft : 'G1', 'G5' or both (default) [names]
    gear_body : 'root' (default) or 'bore', see above
    bearing_z : axial bearing position |z| [m], 0.1 ≤ |z| ≤ 0.29
    material : shaft material (default steel; a stiffer one gives the rigid-shaft limit)
    low_load : apply the ISO low-load correction to the mesh stiffness
    coupling : 'end' (default), 'half' or 'shaft': where the drive and the loads act (see above)
    drive_coupling_stiffness : torsional stiffness of the G3 drive stub [N·m/rad]; ``None`` = the bore shaft
    """
    from dataclasses import replace as _replace


    check_choice("gear_body", gear_body, ("root", "bore"))
    check_choice("coupling", coupling, ("end", "half", "shaft"))
    if drive_coupling_stiffness is not None:
        check_real("drive_coupling_stiffness", drive_coupling_stiffness, 1e3, 1e10, unit="N·m/rad")
    check_real("bearing_z", bearing_z, 0.1, SHAFT_HALF_LENGTH - 0.01, unit="m")
    mat = material or STEEL
    g, pos = gears(), layout(layout_kind)
    lumped = {x.name: x for x in lumped_model(layout_kind=layout_kind).gears}
    loads = (load_shaft,) if isinstance(load_shaft, str) else tuple(load_shaft)
    for ls in loads:
        if ls not in LOAD_SHAFTS:
            raise ValueError(f"load_shaft = {load_shaft!r} is invalid: must be among {LOAD_SHAFTS}")
    z_gear = FACE_WIDTH + 0.5 * GROOVE_WIDTH          # gear faces at ±0.16 m
    z_half = 0.5 * (FACE_WIDTH + GROOVE_WIDTH)         # half centres at ±0.10 m
    shafts, on, bearings = [], [], []
    for name in ("G1", "G2", "G3", "G4", "G5"):
        d = TEETH_BORE[name][1]
        z0 = -SHAFT_HALF_LENGTH - (COUPLING_LENGTH if name == DRIVE_SHAFT else 0.0)
        z1 = SHAFT_HALF_LENGTH + (COUPLING_LENGTH if name in LOAD_SHAFTS else 0.0)
        d_left = d
        if name == DRIVE_SHAFT and drive_coupling_stiffness is not None:
            length = -z_gear - z0
            d_left = (32.0 * drive_coupling_stiffness * length / (math.pi * mat.shear_modulus)) ** 0.25
        d_body = lumped[name].root_diameter if gear_body == "root" else d
        segs = (ShaftSegment(z0, -z_gear, d_left), ShaftSegment(-z_gear, z_gear, d_body), ShaftSegment(z_gear, z1, d))
        shafts.append(Shaft(name, pos[name], segs, material=mat, n_elements=n_elements))
        on.append(GearOnShaft(name, name, g[name], 0.0))
        m_half = lumped[name].half_mass
        kr = BEARING_RADIAL[name]
        cr = 2 * 0.02 * math.sqrt(kr * m_half)
        for side, z in (("L", -bearing_z), ("R", bearing_z)):
            located = side == "L" and name in ("G2", "G4")
            ka = BEARING_AXIAL_LOCATED if located else 0.0
            bearings.append(Bearing(f"{name}-{side}", name, z, kr, axial_stiffness=ka, radial_damping=cr,
                                    axial_damping=2 * 0.02 * math.sqrt(ka * m_half), kind="fixed" if located else "floating"))
    meshes = tuple(Mesh(pname, drv, dvn, slices_per_half=slices_per_half, damping_ratio=mesh_damping_ratio,
                        backlash=BACKLASH, stiffness_shape=stiffness_shape)
                   for pname, (_, _, drv, dvn) in PAIRS.items())
    if coupling == "half":
        drive_z, load_z = -z_half, z_half
    elif coupling == "end":
        drive_z, load_z = -SHAFT_HALF_LENGTH, SHAFT_HALF_LENGTH
    else:
        drive_z, load_z = -SHAFT_HALF_LENGTH - COUPLING_LENGTH, SHAFT_HALF_LENGTH + COUPLING_LENGTH
    train = GearTrain(name="seed001-power-split", shafts=tuple(shafts), gears=tuple(on), bearings=tuple(bearings),
                      meshes=meshes, drive_shaft=DRIVE_SHAFT, load_shaft=loads if len(loads) > 1 else loads[0],
                      drive_z=drive_z,
                      load_z=(load_z,) * len(loads) if len(loads) > 1 else load_z)
    pr, tq = pairs(), pinion_torques()
    scaled = []
    for m in train.meshes:
        ch = {}
        if low_load:
            k_core = iso6336_stiffness(train.gear_pair(m)).k_mean
            k_ours = iso6336_stiffness(pr[m.name], torque=tq[m.name]).k_mean
            ch["stiffness_scale"] = k_ours / k_core
        # the core's mesh damping uses the equivalent mass of the rigid half bodies only (annulus from the
        # shaft section to the reference diameter); scale ζ so that c_m equals the lumped model's, whose
        # equivalent mass takes the whole half (with gear_body='root' the annulus of G3 holds 25 % of it)
        me = []
        for body in ("core", "full"):
            inv = 0.0
            for gname in (m.pinion, m.gear):
                lg = lumped[gname]
                rb = lg.base_radius
                if body == "full":
                    jp = lg.half_inertia
                else:
                    di = max(lg.root_diameter if gear_body == "root" else TEETH_BORE[gname][1], TEETH_BORE[gname][1])
                    dr = lg.reference_diameter
                    mass = lg.gear.material.density * math.pi / 4 * (dr**2 - di**2) * FACE_WIDTH
                    jp = mass / 8 * (dr**2 + di**2)
                inv += rb * rb / jp
            me.append(1.0 / inv)
        ch["damping_ratio"] = min(1.0, mesh_damping_ratio * math.sqrt(me[1] / me[0]))
        scaled.append(_replace(m, **ch))
    return train.with_(meshes=tuple(scaled))


def default():
    """The seed 001 train for the Exudyn core (:func:`gearbox`)."""
    return gearbox()
