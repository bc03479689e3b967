"""Reference rotors of the peer benchmark against ROSS: a spur-geared two-shaft rotor and a
single shaft, defined identically for gearbox_mbs and for ROSS (ross-rotordynamics).

Given by the issue (all SI):

* Material: steel, E = 211 GPa, G = 81.2 GPa (ν = E/2G − 1 = 0.2993), ρ = 7810 kg/m³.
* Geared rotor: two identical shafts Ø 0.10 m × 1.0 m, bearings at both ends with
  k_xx = k_yy = 1·10⁸ N/m (no cross terms, no axial or tilt stiffness); gear 1 at mid-span of shaft 1:
  10 kg, I_d = 0.03, I_p = 0.05 kg·m², 20 teeth, pitch Ø 0.20 m; gear 2 at mid-span of shaft 2:
  40 kg, I_d = 0.45, I_p = 0.85 kg·m², 40 teeth, pitch Ø 0.40 m; pressure angle 20°, spur;
  constant mesh stiffness 1·10⁹ N/m along the line of action.
* Single shaft: Ø 0.30 m × 2.0 m on two end bearings of 1·10⁹ N/m.

Chosen here (the issue leaves them open) — values and reasons:

* Line of centres along +x (shaft 2 at x = 0.30 m = sum of the pitch radii); gear 1 drives with
  positive spin about +z, the line of action is t = (sin α, cos α, 0). This is ROSS's
  ``orientation_angle = 0`` layout (its coupling row is (sin α, cos α) on the lateral DOFs).
* Discretisation: 10 equal elements per 1 m shaft in ROSS (132 DOF: the size of the issue's speed
  figures); our Exudyn beams are linear two-node elements and need more (``n_elements``, default 40)
  for the same accuracy — the benchmark states the count it used.
* Timoshenko shear coefficient: Cowper's 6(1+ν)/(7+6ν) for a solid circle in both codes.
* Time-response case: 1000 rpm of shaft 1, a rotating force of an unbalance
  m·e = 1·10⁻³ kg·m on gear 1 (e = 0.1 mm), F = m e Ω² r(t) (cos Ωt, sin Ωt), plus a torque ripple
  T = 2 N·m · r(t) sin(2π·50 Hz·t) on gear 1, both switched on with a cosine ramp r(t) of 20 ms (ROSS's
  Newmark starts from zero acceleration: the ramp makes both codes start from the same consistent
  state). The torque ripple is there because an unbalance alone hardly deflects the mesh: with free
  torsion the gears rotate to follow gear 1's motion along the line of action (δ ≈ 10⁻¹² m, 10⁻⁴ of
  the gear displacement), below the spin-integration error of a nonlinear spinning model; with these
  amplitudes unbalance and torque ripple contribute lateral motion of the same order. Bearing damping
  c_xx = c_yy = 2·10³ N·s/m so that the start-up transient decays (ζ ≈ 3 % on the first bending
  modes) and a steady window exists (RMS over 0.1–0.2 s), and mesh damping ζ = 0.05 (ROSS's
  ``mesh_damping_ratio``, c = 2ζ√(k m_eq), following k(t) in the TVMS case) — without it the TVMS
  sidebands n·f_mesh ± 50 Hz excite lightly damped modes at 1–3 kHz, where neither code's 10-element
  shafts are converged, and the mesh-deflection RMS becomes a property of the discretisation.
  Δt = 5·10⁻⁵ s (constant stiffness) and 1·10⁻⁵ s (TVMS), 0.2 s simulated (the issue's figures).
* TVMS case: ROSS's ``GearElementTVMS`` computes mass and inertia from geometry; spur gears of
  module 10 mm (= 0.20 m / 20 teeth), face width 50 mm, bore 0.10 m (the shaft). ROSS's
  potential-energy stiffness table over one mesh period is handed to our model, so both integrate
  the same k(θ₁) and the same gear masses.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from gearbox_mbs.errors import check_int, check_real, ParameterError
from gearbox_mbs.inputs.gears import HelicalGear
from gearbox_mbs.inputs.material import Material
from gearbox_mbs.inputs.train import Bearing, GearOnShaft, GearTrain, Mesh, Shaft, ShaftSegment

SPEED_RPM_MODAL = (0.0, 3000.0)


#: the benchmark's steel: E = 211 GPa and G = 81.2 GPa given, so ν = E / (2G) − 1; ρ = 7810 kg/m³
ROSS_STEEL = Material(youngs_modulus=211e9, poisson_ratio=211e9 / (2.0 * 81.2e9) - 1.0, density=7810.0,
                      name="steel (ROSS reference)")


@dataclass(frozen=True)
class RefGear:
    """A gear given by mass and inertia (a rigid disk on a shaft node).

    Parameters
    ----------
    mass : [kg]; Id : diametral inertia [kg·m²]; Ip : polar inertia [kg·m²]
    teeth : number of teeth [-]; pitch_diameter : [m]
    """

    mass: float
    Id: float
    Ip: float
    teeth: int
    pitch_diameter: float

    def __post_init__(self):
        check_real("mass", self.mass, 0.0, 1e6, lo_open=True, unit="kg")
        check_real("Id", self.Id, 0.0, 1e6, lo_open=True, unit="kg·m²")
        check_real("Ip", self.Ip, 0.0, 1e6, lo_open=True, unit="kg·m²")
        check_int("teeth", self.teeth, 5, 1000)
        check_real("pitch_diameter", self.pitch_diameter, 0.0, 20.0, lo_open=True, unit="m")


@dataclass(frozen=True)
class GearedRotor:
    """Two identical shafts on end bearings, one spur gear at mid-span of each, one mesh.

    Parameters
    ----------
    material : :class:`~gearbox_mbs.inputs.material.Material`
    shaft_length, shaft_diameter : [m]
    n_elements : beam elements per shaft [-] (even: a node at mid-span)
    bearing_k : radial bearing stiffness k_xx = k_yy [N/m]; bearing_c : radial damping [N·s/m]
    gear1, gear2 : :class:`RefGear` (gear 1 = driving, on shaft 1)
    pressure_angle : [rad]
    mesh_stiffness : constant mesh stiffness along the line of action [N/m]
    """

    material: Material = ROSS_STEEL
    shaft_length: float = 1.0
    shaft_diameter: float = 0.10
    n_elements: int = 40
    bearing_k: float = 1e8
    bearing_c: float = 0.0
    gear1: RefGear = field(default_factory=lambda: RefGear(10.0, 0.03, 0.05, 20, 0.20))
    gear2: RefGear = field(default_factory=lambda: RefGear(40.0, 0.45, 0.85, 40, 0.40))
    pressure_angle: float = math.radians(20.0)
    mesh_stiffness: float = 1e9

    def __post_init__(self):
        check_real("shaft_length", self.shaft_length, 0.0, 100.0, lo_open=True, unit="m")
        check_real("shaft_diameter", self.shaft_diameter, 0.0, 10.0, lo_open=True, unit="m")
        check_int("n_elements", self.n_elements, 2, 2000)
        if self.n_elements % 2:

            raise ParameterError("n_elements", self.n_elements, "must be even (a node at mid-span for the gear)")
        check_real("bearing_k", self.bearing_k, 0.0, 1e14, lo_open=True, unit="N/m")
        check_real("bearing_c", self.bearing_c, 0.0, 1e9, unit="N·s/m")
        check_real("pressure_angle", self.pressure_angle, 0.0, math.radians(45.0), lo_open=True, unit="rad")
        check_real("mesh_stiffness", self.mesh_stiffness, 0.0, 1e14, lo_open=True, unit="N/m")

    @property
    def center_distance(self) -> float:
        """Sum of the pitch radii [m]."""
        return 0.5 * (self.gear1.pitch_diameter + self.gear2.pitch_diameter)

    @property
    def ratio(self) -> float:
        """Speed ratio |Ω₂/Ω₁| = z₁/z₂ [-]."""
        return self.gear1.teeth / self.gear2.teeth

    def with_(self, **changes) -> "GearedRotor":
        from dataclasses import replace

        return replace(self, **changes)


@dataclass(frozen=True)
class SingleShaft:
    """A uniform shaft on two end bearings.

    Parameters
    ----------
    material : :class:`~gearbox_mbs.inputs.material.Material`; length, diameter : [m]; n_elements : [-]; bearing_k : [N/m]
    """

    material: Material = ROSS_STEEL
    length: float = 2.0
    diameter: float = 0.30
    n_elements: int = 40
    bearing_k: float = 1e9

    def __post_init__(self):
        check_real("length", self.length, 0.0, 100.0, lo_open=True, unit="m")
        check_real("diameter", self.diameter, 0.0, 10.0, lo_open=True, unit="m")
        check_int("n_elements", self.n_elements, 1, 2000)
        check_real("bearing_k", self.bearing_k, 0.0, 1e14, lo_open=True, unit="N/m")


@dataclass(frozen=True)
class TimeCase:
    """The time-response case of both codes.

    Parameters
    ----------
    speed_rpm : speed of shaft 1 [1/min]
    unbalance_kgm : m·e on gear 1 [kg·m]; phase : [rad]
    torque_amplitude : amplitude of a torque ripple T(t) = T₀ r(t) sin(2π f_T t) on gear 1 about +z [N·m]
    torque_frequency_hz : its frequency f_T [Hz]
    ramp_s : cosine ramp of the force amplitude [s]
    bearing_c : radial bearing damping in this case [N·s/m]
    mesh_damping_ratio : mesh damping ratio ζ, c = 2ζ√(k m_eq) (ROSS's ``mesh_damping_ratio``) [-]
    dt_const, dt_tvms : Newmark steps with constant / time-varying mesh stiffness [s]
    t_end : simulated time [s]; steady_start : start of the RMS window [s]
    series_dt : spacing of the stored time series [s]
    tvms_module, tvms_width, tvms_bore : ROSS ``GearElementTVMS`` geometry [m]
    """

    speed_rpm: float = 1000.0
    unbalance_kgm: float = 1e-3
    phase: float = 0.0
    torque_amplitude: float = 2.0
    torque_frequency_hz: float = 50.0
    ramp_s: float = 0.02
    bearing_c: float = 2e3
    mesh_damping_ratio: float = 0.05
    dt_const: float = 5e-5
    dt_tvms: float = 1e-5
    t_end: float = 0.2
    steady_start: float = 0.1
    series_dt: float = 5e-5
    tvms_module: float = 0.01
    tvms_width: float = 0.05
    tvms_bore: float = 0.10

    def __post_init__(self):
        check_real("speed_rpm", self.speed_rpm, 0.0, 1e5, lo_open=True, unit="1/min")
        check_real("unbalance_kgm", self.unbalance_kgm, 0.0, 10.0, unit="kg·m")
        check_real("torque_amplitude", self.torque_amplitude, 0.0, 1e7, unit="N·m")
        check_real("torque_frequency_hz", self.torque_frequency_hz, 0.0, 1e5, lo_open=True, unit="Hz")
        check_real("ramp_s", self.ramp_s, 0.0, 10.0, lo_open=True, unit="s")
        check_real("bearing_c", self.bearing_c, 0.0, 1e9, unit="N·s/m")
        check_real("mesh_damping_ratio", self.mesh_damping_ratio, 0.0, 1.0)
        check_real("dt_const", self.dt_const, 0.0, 0.1, lo_open=True, unit="s")
        check_real("dt_tvms", self.dt_tvms, 0.0, 0.1, lo_open=True, unit="s")
        check_real("t_end", self.t_end, 0.0, 100.0, lo_open=True, unit="s")
        check_real("steady_start", self.steady_start, 0.0, self.t_end, hi_open=True, unit="s")

    @property
    def omega(self) -> float:
        """Ω of shaft 1 [rad/s]."""
        return self.speed_rpm * math.pi / 30.0


def geared_rotor(n_elements: int = 40, bearing_c: float = 0.0) -> GearedRotor:
    """The issue's geared rotor with ``n_elements`` beam elements per shaft."""
    return GearedRotor(n_elements=n_elements, bearing_c=bearing_c)


def single_shaft(n_elements: int = 40) -> SingleShaft:
    """The issue's single shaft Ø 0.30 m × 2.0 m on 1·10⁹ N/m end bearings."""
    return SingleShaft(n_elements=n_elements)


def time_case() -> TimeCase:
    """The time-response case (see the module docstring)."""
    return TimeCase()


def _shaft(name: str, x: float, mat: Material, length: float, diameter: float, n_elements: int):
    """A uniform reference shaft along z from 0 to ``length`` at (x, 0), no material damping (as ROSS)."""

    return Shaft(name, (x, 0.0), (ShaftSegment(0.0, length, diameter),), material=mat,
                 n_elements=n_elements, damping_beta=0.0)


def geared_train(rotor: GearedRotor | None = None, gears=None, stiffness_table=None, bearing_c: float | None = None,
                 mesh_damping_ratio: float = 0.0, tooth_width: float = 0.05):
    """The geared reference rotor as a :class:`~gearbox_mbs.inputs.train.GearTrain` (linear formulation).

    Shafts ``shaft1`` at the origin and ``shaft2`` at x = the centre distance (line of centres +x, ROSS's
    ``orientation_angle = 0``); spur gears ``gear1`` (driving, spin +z) and ``gear2`` at mid-span with the given
    mass and inertia; floating, self-aligning bearings (x, y only) ``brg1a/b``, ``brg2a/b`` at the shaft ends;
    the mesh ``mesh`` of law 'linear' (bilateral spring along the line of action). The drive shaft is shaft 1
    and the load shaft shaft 2 (run it with a drive gain 0 and no load torque: free spin, as ROSS).

    Parameters
    ----------
    rotor : :class:`GearedRotor` (default :func:`geared_rotor`)
    gears : ((mass [kg], I_d [kg·m²], I_p [kg·m²]) of gear 1, of gear 2) overriding the rotor's (TVMS case)
    stiffness_table : mesh stiffness [N/m] at equally spaced phases over one mesh period of gear 1 (None =
        the rotor's constant ``mesh_stiffness``)
    bearing_c : radial bearing damping [N·s/m] (None = ``rotor.bearing_c``)
    mesh_damping_ratio : ζ of the mesh, c = 2ζ √(k m_eq) (ROSS's ``mesh_damping_ratio``) [-]
    tooth_width : face width of the spur gears [m] (their faces must lie on the shafts; mass and inertia do not
        depend on it)
    """

    rotor = rotor or geared_rotor()
    gd = gears or ((rotor.gear1.mass, rotor.gear1.Id, rotor.gear1.Ip), (rotor.gear2.mass, rotor.gear2.Id, rotor.gear2.Ip))
    L, c_b = rotor.shaft_length, rotor.bearing_c if bearing_c is None else bearing_c
    shafts, gos, brgs = [], [], []
    for i, (ref, x, (m, jd, jp)) in enumerate(zip((rotor.gear1, rotor.gear2), (0.0, rotor.center_distance), gd), 1):
        shafts.append(_shaft(f"shaft{i}", x, rotor.material, L, rotor.shaft_diameter, rotor.n_elements))
        g = HelicalGear(teeth=ref.teeth, normal_module=ref.pitch_diameter / ref.teeth, helix_angle=0.0,
                        normal_pressure_angle=rotor.pressure_angle, face_width=tooth_width,
                        bore_diameter=rotor.shaft_diameter, material=rotor.material)
        gos.append(GearOnShaft(f"gear{i}", f"shaft{i}", g, z=0.5 * L, mass=m, polar_inertia=jp, diametral_inertia=jd))
        brgs += [Bearing(f"brg{i}{e}", f"shaft{i}", z, rotor.bearing_k, radial_damping=c_b)
                 for e, z in (("a", 0.0), ("b", L))]
    kw = (dict(linear_stiffness=rotor.mesh_stiffness) if stiffness_table is None
          else dict(stiffness_table=tuple(stiffness_table)))
    mesh = Mesh("mesh", "gear1", "gear2", damping_ratio=mesh_damping_ratio, law="linear", **kw)
    return GearTrain("ross-geared-rotor", tuple(shafts), tuple(gos), tuple(brgs), (mesh,), drive_shaft="shaft1",
                     load_shaft="shaft2", drive_z=0.0, load_z=0.0)


def single_train(shaft: SingleShaft | None = None):
    """The single reference shaft on its two end bearings as a gear train without gears (linear formulation)."""

    sp = shaft or single_shaft()
    s = _shaft("shaft", 0.0, sp.material, sp.length, sp.diameter, sp.n_elements)
    brgs = tuple(Bearing(f"brg{e}", "shaft", z, sp.bearing_k) for e, z in (("a", 0.0), ("b", sp.length)))
    return GearTrain("ross-single-shaft", (s,), (), brgs, (), drive_shaft="shaft", load_shaft="shaft",
                     drive_z=0.0, load_z=0.0)


def ross_spec(rotor: GearedRotor | None = None, single: SingleShaft | None = None, case: TimeCase | None = None,
              ross_elements: int = 10, modal_elements=(10, 40), single_elements=(20, 80), n_modes: int = 24,
              speeds_rpm=SPEED_RPM_MODAL) -> dict:
    """The JSON-able specification read by ``validation/ross_side.py`` (the single source of the numbers)."""
    rotor = rotor or geared_rotor()
    single = single or single_shaft()
    case = case or time_case()
    mat = {**asdict(rotor.material), "shear_modulus": rotor.material.shear_modulus}   # ROSS takes E and G
    return dict(
        material=mat,
        geared=dict(shaft_length=rotor.shaft_length, shaft_diameter=rotor.shaft_diameter, n_elements=ross_elements,
                    bearing_k=rotor.bearing_k, pressure_angle=rotor.pressure_angle,
                    mesh_stiffness=rotor.mesh_stiffness, gear1=asdict(rotor.gear1), gear2=asdict(rotor.gear2)),
        single=dict(length=single.length, diameter=single.diameter, bearing_k=single.bearing_k,
                    n_elements_list=list(single_elements), speeds_rpm=[0.0]),
        modal=dict(geared_elements=list(modal_elements), speeds_rpm=list(speeds_rpm), n_modes=n_modes),
        time=dict(speed_rpm=case.speed_rpm, unbalance_kgm=case.unbalance_kgm, phase=case.phase, ramp_s=case.ramp_s,
                  torque_amplitude=case.torque_amplitude, torque_frequency_hz=case.torque_frequency_hz,
                  bearing_c=case.bearing_c, mesh_damping_ratio=case.mesh_damping_ratio, dt_const=case.dt_const,
                  dt_tvms=case.dt_tvms, t_end=case.t_end,
                  steady_start=case.steady_start, series_dt=case.series_dt,
                  tvms_gear=dict(module=case.tvms_module, width=case.tvms_width, bore_diameter=case.tvms_bore)),
    )
