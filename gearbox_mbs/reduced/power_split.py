"""Lumped translational–torsional model of a parallel-axis herringbone train (seed 001 power split).

The rigid-shaft reference for the Exudyn model: no beams, no housing, pure numpy/scipy.

Bodies and coordinates
----------------------
Every herringbone gear is two rigid *halves* (left L at −z, right R at +z). Each half has four small
coordinates relative to its nominal motion (axis fixed, spin ``s Ω t``): centre displacement x, y, z [m]
and rotation θ about +z [rad]. The halves of one gear are joined by the *groove section* (lateral,
axial and torsional springs of a solid circular section of the root diameter over the distance between
the half centres: the gear ring and the shaft fitted in its bore act together). Each half sits on one
bearing (radial spring in x and y, optional axial spring in z). A gear may carry a constant torque
(the input) and/or a torsional spring to a load turning at constant nominal speed (an output).

Mesh of one helix half (driver a → driven b, both of the same side L or R)
-------------------------------------------------------------------------
With the tooth normal n of the half (:func:`gearbox_mbs.geometry.involute.tooth_normal`, frame from the
driver's axis to the driven axis, drive sense = the driver's spin sign s_a) and base radii r_ba, r_bb::

    δ = (u_a − u_b)·n + cos β_b (s_a r_ba θ_a − s_b r_bb θ_b) + (e_a(t) − e_b(t))·n

(u = (x, y, z) of the half centre, e(t) a rotating eccentricity of the gear). The force of a on b is
F n with F = k(t) δ on the drive flank (δ > 0), F = k(t)(δ + j_bn) on the back flank (δ < −j_bn) and
0 in between (j_bn = j_t cos α_wt cos β_b the normal backlash), plus c_m δ̇ while in contact. k(t) is
the thin-slice mesh stiffness of the half (:class:`gearbox_mbs.geometry.slices.HelixSlices`, mean =
ISO 6336-1 c_γα·b) at the mesh phase φ(t) = φ_0 + f_m t; the initial phases φ_0 of all meshes follow
from the layout and the tooth thicknesses (:func:`mesh_phases`), so the relative phasing of the meshes
on an idler is the physical one.

Result channels (docs/architecture.md names)
---------------------------------
``mesh_force.<pair>.<L|R>`` (force of driver on driven along n [N]) and its x/y/z components,
``mesh_deflection.<pair>.<L|R>`` (δ [m]), ``dte.<pair>.<L|R>`` (s_a r_ba θ_a − s_b r_bb θ_b, the
seed's torsional DTE in the transverse plane [m]), ``bearing_force.<gear>-<L|R>.<x|y|z>`` (force of the
shaft on the housing, k u + c u̇ [N]), ``centre.<gear>.<L|R>.<x|y>`` [m], ``speed.<gear>`` [rad/s],
``torque.<gear>`` (input torque, or the load-spring torque of an output [N·m]) and
``vibration_energy`` (½ vᵀ M v of the vibration velocities [J]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import check_choice, check_int, check_real, ParameterError
from gearbox_mbs.geometry.involute import (inv, pair_geometry, reference_diameter, tooth_normal,
                                           transverse_pressure_angle)
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.slices import HelixSlices
from gearbox_mbs.inputs.gears import check_name, GearPair, HerringboneGear
from gearbox_mbs.post.results import Results

__all__ = ["LumpedGear", "LumpedMesh", "PowerSplitModel", "Assembled", "StaticSolution", "assemble",
           "mesh_phases", "static_solution", "simulate", "natural_frequencies", "HALVES"]

HALVES = ("L", "R")
_SIDES = ("L", "R", "both")


@dataclass(frozen=True)
class LumpedGear:
    """One herringbone gear on its (rigid) shaft.

    Parameters
    ----------
    name : label used in channel names (e.g. ``G3``)
    gear : :class:`HerringboneGear`
    position : axis position (x, y) [m]
    spin_sign : +1 counter-clockwise about +z, −1 clockwise [-]
    bearing_radial_stiffness : radial stiffness of each of the two bearings (one per half) [N/m]
    bearing_axial_stiffness : axial stiffness of the (left, right) bearing [N/m]; (0, 0) = axially
        floating gear (located by its meshes only)
    torque : constant external torque in the spin sense [N·m] (> 0 drives: the input)
    torque_side : half that receives ``torque``: 'L', 'R' or 'both' (split equally)
    load_stiffness : torsional stiffness of the output shaft to a load turning at constant nominal speed
        [N·m/rad] (0 = no load)
    load_side : half the load shaft is attached to: 'L', 'R' or 'both'
    eccentricity : geometric eccentricity (radial run-out / 2) of the gear, rotating with it [m]
    eccentricity_phase : its angle at t = 0 [rad]
    groove_stiffness : (lateral [N/m], axial [N/m], torsional [N·m/rad]) of the section between the
        halves; ``None`` = solid section of the root diameter (see module docstring)
    """

    name: str
    gear: HerringboneGear
    position: tuple[float, float]
    spin_sign: int
    bearing_radial_stiffness: float = 1.0e9
    bearing_axial_stiffness: tuple[float, float] = (0.0, 0.0)
    torque: float = 0.0
    torque_side: str = "L"
    load_stiffness: float = 0.0
    load_side: str = "R"
    eccentricity: float = 0.0
    eccentricity_phase: float = 0.0
    groove_stiffness: tuple[float, float, float] | None = None

    def __post_init__(self):
        check_name("name", self.name)
        if not isinstance(self.gear, HerringboneGear):
            raise ParameterError("gear", type(self.gear).__name__, "must be a HerringboneGear")
        if len(self.position) != 2:
            raise ParameterError("position", self.position, "must be (x, y) in m")
        for i, p in enumerate(self.position):
            check_real(f"position[{i}]", p, -100.0, 100.0, unit="m")
        check_choice("spin_sign", self.spin_sign, (1, -1))
        check_real("bearing_radial_stiffness", self.bearing_radial_stiffness, 0.0, 1e13, lo_open=True, unit="N/m")
        if len(self.bearing_axial_stiffness) != 2:
            raise ParameterError("bearing_axial_stiffness", self.bearing_axial_stiffness, "must be (left, right) in N/m")
        for i, k in enumerate(self.bearing_axial_stiffness):
            check_real(f"bearing_axial_stiffness[{i}]", k, 0.0, 1e13, unit="N/m")
        check_real("torque", self.torque, -1e8, 1e8, unit="N·m")
        check_choice("torque_side", self.torque_side, _SIDES)
        check_real("load_stiffness", self.load_stiffness, 0.0, 1e13, unit="N·m/rad")
        check_choice("load_side", self.load_side, _SIDES)
        check_real("eccentricity", self.eccentricity, 0.0, 1e-3, unit="m")
        check_real("eccentricity_phase", self.eccentricity_phase, -100.0, 100.0, unit="rad")
        if self.groove_stiffness is not None:
            if len(self.groove_stiffness) != 3:
                raise ParameterError("groove_stiffness", self.groove_stiffness,
                                     "must be (lateral N/m, axial N/m, torsional N·m/rad)")
            for i, k in enumerate(self.groove_stiffness):
                check_real(f"groove_stiffness[{i}]", k, 0.0, 1e15, lo_open=True)

    # ------------------------------------------------------------------ derived properties
    @property
    def reference_diameter(self) -> float:
        """d = z m_n / cos β [m]."""
        g = self.gear
        return reference_diameter(g.teeth, g.normal_module, g.helix_angle)

    @property
    def root_diameter(self) -> float:
        """d_f = d − 2 m_n (h_fP − x) [m]."""
        g = self.gear
        return self.reference_diameter - 2.0 * g.normal_module * (g.dedendum_coef - g.profile_shift)

    @property
    def base_radius(self) -> float:
        """r_b = d cos α_t / 2 [m]."""
        g = self.gear
        return 0.5 * self.reference_diameter * math.cos(transverse_pressure_angle(g.normal_pressure_angle,
                                                                                  g.helix_angle))

    @property
    def half_mass(self) -> float:
        """Mass of one half [kg]: solid disc of the reference diameter over the face width (the shaft fills
        the bore) plus half of the groove section (solid disc of the root diameter)."""
        g, rho = self.gear, self.gear.material.density
        return rho * math.pi / 4.0 * (self.reference_diameter**2 * g.face_width
                                      + self.root_diameter**2 * 0.5 * g.gap_width)

    @property
    def half_inertia(self) -> float:
        """Polar moment of inertia of one half about its axis [kg·m²] (same bodies as :attr:`half_mass`)."""
        g, rho = self.gear, self.gear.material.density
        return rho * math.pi / 32.0 * (self.reference_diameter**4 * g.face_width
                                       + self.root_diameter**4 * 0.5 * g.gap_width)

    @property
    def half_distance(self) -> float:
        """Axial distance between the half centres b + gap [m]."""
        return self.gear.face_width + self.gear.gap_width

    def groove(self) -> tuple[float, float, float]:
        """(lateral [N/m], axial [N/m], torsional [N·m/rad]) stiffness between the half centres: a solid
        section of the root diameter d_f over L = b + gap; lateral = Timoshenko guided beam
        1 / (L³/(12 E I) + L/(κ G A)), κ = 0.9."""
        if self.groove_stiffness is not None:
            return tuple(float(v) for v in self.groove_stiffness)
        mat = self.gear.material
        d, length = self.root_diameter, self.half_distance
        area, i_ax = math.pi * d**2 / 4.0, math.pi * d**4 / 64.0
        lateral = 1.0 / (length**3 / (12.0 * mat.youngs_modulus * i_ax)
                         + length / (0.9 * mat.shear_modulus * area))
        return (lateral, mat.youngs_modulus * area / length, mat.shear_modulus * 2.0 * i_ax / length)


@dataclass(frozen=True)
class LumpedMesh:
    """A herringbone mesh between two :class:`LumpedGear` s.

    Parameters
    ----------
    pair : :class:`GearPair` of the two gears (its pinion/gear are the ``gear`` objects of the driver and
        the driven gear in either order; its name labels the channels)
    driver, driven : names of the driving and the driven gear
    stagger : mesh-phase offset of the right half relative to the left [cycles] (0 = apex aligned)
    phase : mesh phase of the left half at t = 0 [cycles]; ``None`` = from the layout (:func:`mesh_phases`)
    pinion_torque : pinion torque for the ISO 6336-1 low-load correction of k_mean [N·m]; ``None`` = none
    stiffness_scale : factor on the ISO mean stiffness [-]
    """

    pair: GearPair
    driver: str
    driven: str
    stagger: float = 0.0
    phase: float | None = None
    pinion_torque: float | None = None
    stiffness_scale: float = 1.0

    def __post_init__(self):
        if not isinstance(self.pair, GearPair) or not self.pair.is_herringbone:
            raise ParameterError("pair", self.pair, "must be a herringbone GearPair")
        if self.pair.internal:
            raise ParameterError("pair.internal", True, "the power-split model takes external meshes only")
        check_name("driver", self.driver)
        check_name("driven", self.driven)
        if self.driver == self.driven:
            raise ParameterError("driven", self.driven, "must differ from the driver")
        check_real("stagger", self.stagger, -10.0, 10.0, unit="cycles")
        if self.phase is not None:
            check_real("phase", self.phase, -1e3, 1e3, unit="cycles")
        if self.pinion_torque is not None:
            check_real("pinion_torque", self.pinion_torque, 0.0, 1e9, unit="N·m")
        check_real("stiffness_scale", self.stiffness_scale, 0.0, 100.0, lo_open=True)

    @property
    def name(self) -> str:
        return self.pair.name


@dataclass(frozen=True)
class PowerSplitModel:
    """A parallel-axis herringbone train: gears, meshes, speed and the modelling options.

    Parameters
    ----------
    gears : tuple of :class:`LumpedGear`
    meshes : tuple of :class:`LumpedMesh` (a tree: every gear but the input is driven by exactly one mesh)
    input_gear : name of the gear turning at ``input_speed_rpm``
    input_speed_rpm : input speed [1/min]
    mesh_damping_ratio : ζ of each half mesh, c_m = 2 ζ √(k_mean m_e) (m_e torsional equivalent mass) [-]
    bearing_damping_ratio : ζ of each bearing spring with the half mass [-]
    groove_damping_ratio : ζ of the groove springs with half the half mass (relative mode) [-]
    load_damping_ratio : ζ of an output load spring with the gear's polar inertia [-]
    gravity : gravitational acceleration (g_x, g_y) [m/s²]
    stiffness : 'slices' (thin-slice time-varying stiffness) or 'constant' (k_mean)
    n_slices : slices per half for 'slices' [-]
    stiffness_shape : single-pair shape of :class:`HelixSlices` ('smooth' or 'constant')
    backlash : True = backlash dead zone and back-flank contact; False = drive flank always in contact
    """

    gears: tuple[LumpedGear, ...]
    meshes: tuple[LumpedMesh, ...]
    input_gear: str
    input_speed_rpm: float
    mesh_damping_ratio: float = 0.05
    bearing_damping_ratio: float = 0.02
    groove_damping_ratio: float = 0.02
    load_damping_ratio: float = 0.2
    gravity: tuple[float, float] = (0.0, 0.0)
    stiffness: str = "slices"
    n_slices: int = 20
    stiffness_shape: str = "smooth"
    backlash: bool = True

    def __post_init__(self):
        object.__setattr__(self, "gears", tuple(self.gears))
        object.__setattr__(self, "meshes", tuple(self.meshes))
        names = [g.name for g in self.gears]
        if len(set(names)) != len(names) or not names:
            raise ParameterError("gears", names, "must be a non-empty tuple of uniquely named LumpedGear")
        for g in self.gears:
            if not isinstance(g, LumpedGear):
                raise ParameterError("gears", type(g).__name__, "must contain LumpedGear")
        check_choice("input_gear", self.input_gear, names)
        check_real("input_speed_rpm", self.input_speed_rpm, 0.0, 1e6, lo_open=True, unit="1/min")
        for f in ("mesh_damping_ratio", "bearing_damping_ratio", "groove_damping_ratio", "load_damping_ratio"):
            check_real(f, getattr(self, f), 0.0, 5.0)
        if len(self.gravity) != 2:
            raise ParameterError("gravity", self.gravity, "must be (g_x, g_y) in m/s²")
        for i, gv in enumerate(self.gravity):
            check_real(f"gravity[{i}]", gv, -1e3, 1e3, unit="m/s²")
        check_choice("stiffness", self.stiffness, ("slices", "constant"))
        check_int("n_slices", self.n_slices, 1, 500)
        check_choice("stiffness_shape", self.stiffness_shape, ("smooth", "constant"))
        by = {g.name: g for g in self.gears}
        driven = set()
        for m in self.meshes:
            if not isinstance(m, LumpedMesh):
                raise ParameterError("meshes", type(m).__name__, "must contain LumpedMesh")
            for who in (m.driver, m.driven):
                if who not in by:
                    raise ParameterError(f"meshes[{m.name}]", who, f"unknown gear; known: {names}")
            if {id(m.pair.pinion), id(m.pair.gear)} != {id(by[m.driver].gear), id(by[m.driven].gear)} and \
                    {m.pair.pinion, m.pair.gear} != {by[m.driver].gear, by[m.driven].gear}:
                raise ParameterError(f"meshes[{m.name}].pair", m.name,
                                     f"pinion/gear must be the gears of {m.driver} and {m.driven}")
            if by[m.driver].spin_sign == by[m.driven].spin_sign:
                raise ParameterError(f"{m.driven}.spin_sign", by[m.driven].spin_sign,
                                     f"an external mesh turns {m.driven} opposite to {m.driver}")
            if m.driven in driven or m.driven == self.input_gear:
                raise ParameterError(f"meshes[{m.name}].driven", m.driven, "each gear but the input is driven once")
            driven.add(m.driven)
            a = math.dist(by[m.driver].position, by[m.driven].position)
            aw = pair_geometry(m.pair).center_distance
            if abs(a - aw) > 1e-6 * aw:
                raise ParameterError(f"{m.driven}.position", by[m.driven].position,
                                     f"axis distance {a:.6f} m to {m.driver} must equal the centre distance "
                                     f"{aw:.6f} m of {m.name}")
        if driven | {self.input_gear} != set(names):
            raise ParameterError("meshes", sorted(set(names) - driven - {self.input_gear}), "gears not driven by any mesh")

    def gear(self, name: str) -> LumpedGear:
        for g in self.gears:
            if g.name == name:
                return g
        raise ParameterError("gear", name, f"unknown; known: {[g.name for g in self.gears]}")

    def spin_speeds(self) -> dict[str, float]:
        """Nominal speed magnitudes Ω of all gears [rad/s] (fixed axes: Ω_b = Ω_a z_a / z_b)."""
        om = {self.input_gear: 2.0 * math.pi * self.input_speed_rpm / 60.0}
        for m in self._ordered_meshes():
            om[m.driven] = om[m.driver] * self.gear(m.driver).gear.teeth / self.gear(m.driven).gear.teeth
        return om

    def mesh_frequency_hz(self, mesh: str | None = None) -> float:
        """Mesh frequency f_m = z Ω / (2π) [Hz] (equal for all meshes of a fixed-axis train)."""
        om = self.spin_speeds()
        m = self.meshes[0] if mesh is None else next(x for x in self.meshes if x.name == mesh)
        return self.gear(m.driver).gear.teeth * om[m.driver] / (2.0 * math.pi)

    def _ordered_meshes(self) -> list[LumpedMesh]:
        done, out, todo = {self.input_gear}, [], list(self.meshes)
        while todo:
            nxt = [m for m in todo if m.driver in done]
            if not nxt:
                raise ParameterError("meshes", [m.name for m in todo], "not connected to the input gear")
            for m in nxt:
                out.append(m)
                done.add(m.driven)
                todo.remove(m)
        return out


# ---------------------------------------------------------------------------- mesh phases from the layout
def _base_half_thickness(g: LumpedGear, backlash: float) -> float:
    """Half tooth-thickness angle at the base circle ψ_b = π/(2z) + 2 x tan α_n / z + inv α_t, thinned by
    j_t / (4 r) for a backlash j_t shared equally by the two gears of a mesh [rad]."""
    gg = g.gear
    at = transverse_pressure_angle(gg.normal_pressure_angle, gg.helix_angle)
    psi = math.pi / (2 * gg.teeth) + 2 * gg.profile_shift * math.tan(gg.normal_pressure_angle) / gg.teeth + float(inv(at))
    return psi - backlash / (2.0 * g.reference_diameter)


def mesh_phases(model: PowerSplitModel) -> dict[str, float]:
    """Mesh phase of each mesh at t = 0 [cycles, in [0, 1)]: position of the newest tooth pair on the path
    of contact, in base pitches from the start of contact, at the left half centre.

    The input gear has a tooth centred on the +x axis at t = 0. Along the tree, the contact position on
    the line of action fixes the angular position of each driven gear (its teeth mesh with the driver's),
    which fixes the phase of the meshes it drives. Involute kinematics: a flank on the side σ of a tooth
    (σ = +1 counter-clockwise side) has its base point at χ + σ ψ_b (χ = angle of the tooth centre) and
    touches the line of action at the distance r_b σ (χ + σ ψ_b − τ) from the tangent point at angle τ;
    a driver (spin s_a) pushes with σ = s_a, the driven gear is pushed on σ = s_a as well.
    """
    chi = {model.input_gear: 0.0}
    out = {}
    for m in model._ordered_meshes():
        a, b = model.gear(m.driver), model.gear(m.driven)
        geom = pair_geometry(m.pair)
        ec = np.subtract(b.position, a.position)
        ec = ec / np.linalg.norm(ec)
        e_t = np.array([-ec[1], ec[0]])
        t = a.spin_sign * math.cos(geom.alpha_wt) * e_t + math.sin(geom.alpha_wt) * ec
        ang_t = math.atan2(t[1], t[0])
        sig = a.spin_sign
        tau_a = ang_t - sig * 0.5 * math.pi
        tau_b = ang_t + sig * 0.5 * math.pi
        rba, rbb = a.base_radius, b.base_radius
        p_bt = 2.0 * math.pi * rba / a.gear.teeth
        length = geom.center_distance * math.sin(geom.alpha_wt)  # |T_a T_b|
        rab = 0.5 * (b.reference_diameter + 2.0 * b.gear.normal_module * (b.gear.addendum_coef + b.gear.profile_shift))
        x_start = length - math.sqrt(rab**2 - rbb**2)
        psi_a = _base_half_thickness(a, m.pair.backlash)
        psi_b = _base_half_thickness(b, m.pair.backlash)
        x_a = rba * sig * (chi[m.driver] + sig * psi_a - tau_a)
        out[m.name] = float(((x_a - x_start) / p_bt) % 1.0) if m.phase is None else float(m.phase % 1.0)
        # the driven gear's tooth positions from the contact on the line of action
        ell_b = length - x_a
        chi[m.driven] = sig * ell_b / rbb - sig * psi_b + tau_b
    return out


# ---------------------------------------------------------------------------- assembly
@dataclass
class Assembled:
    """Matrices and tables of a :class:`PowerSplitModel` (SI)."""

    model: PowerSplitModel
    n_dof: int
    mass: np.ndarray            # (n,) diagonal mass matrix [kg, kg·m²]
    K_lin: np.ndarray           # (n, n) bearings, grooves, loads
    C_lin: np.ndarray           # (n, n)
    force: np.ndarray           # (n,) constant external forces (torques, gravity)
    G: np.ndarray               # (M, n) mesh-deflection rows ∂δ/∂q, M = 2 × meshes
    normals: np.ndarray         # (M, 3) tooth normals
    k_mean: np.ndarray          # (M,) ISO mean stiffness [N/m]
    c_mesh: np.ndarray          # (M,) mesh damping [N·s/m]
    j_bn: np.ndarray            # (M,) normal backlash [m]
    k_table: np.ndarray         # (M, N+1) stiffness over one mesh cycle
    phase0: np.ndarray          # (M,) mesh phase at t = 0 [cycles]
    f_mesh: float               # mesh frequency [Hz]
    ecc: list                   # per half mesh: list of (sign·e, ω_signed, phase, n) terms
    labels: list                # (pair, half) per mesh row
    dte_rows: np.ndarray        # (M, n) rows of the torsional DTE
    index: dict                 # (gear, half) → first dof index
    omega: dict                 # gear → nominal speed magnitude [rad/s]
    bearings: list              # (name, dof index, kx, ky, kz, cx, cy, cz)
    load_rows: list             # (gear, dof indices, k, c)
    geom: dict                  # pair name → PairGeometry

    def dof(self, gear: str, half: str, which: str) -> int:
        return self.index[(gear, half)] + "xyzt".index(which)


def _sides(side: str):
    return {"L": (0,), "R": (1,), "both": (0, 1)}[side]


def assemble(model: PowerSplitModel, table_points: int = 2048) -> Assembled:
    """Matrices, mesh rows and stiffness tables of ``model``."""
    gears = model.gears
    n = 8 * len(gears)
    index = {(g.name, h): 8 * i + 4 * j for i, g in enumerate(gears) for j, h in enumerate(HALVES)}
    mass = np.zeros(n)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    f = np.zeros(n)
    bearings, load_rows = [], []

    def add_spring(i, j, k, c):
        for (p, q, s) in ((i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)):
            if p is None or q is None:
                continue
            K[p, q] += s * k
            C[p, q] += s * c

    for g in gears:
        m, inertia = g.half_mass, g.half_inertia
        kl, ka, kt = g.groove()
        for j, h in enumerate(HALVES):
            i0 = index[(g.name, h)]
            mass[i0:i0 + 3] = m
            mass[i0 + 3] = inertia
            kr, kz = g.bearing_radial_stiffness, g.bearing_axial_stiffness[j]
            cr = 2 * model.bearing_damping_ratio * math.sqrt(kr * m)
            cz = 2 * model.bearing_damping_ratio * math.sqrt(kz * m)
            add_spring(i0, None, kr, cr)
            add_spring(i0 + 1, None, kr, cr)
            if kz > 0:
                add_spring(i0 + 2, None, kz, cz)
            bearings.append((f"{g.name}-{h}", i0, kr, kr, kz, cr, cr, cz))
            f[i0] += m * model.gravity[0]
            f[i0 + 1] += m * model.gravity[1]
        iL, iR = index[(g.name, "L")], index[(g.name, "R")]
        zg = model.groove_damping_ratio
        add_spring(iL, iR, kl, 2 * zg * math.sqrt(kl * m / 2))
        add_spring(iL + 1, iR + 1, kl, 2 * zg * math.sqrt(kl * m / 2))
        add_spring(iL + 2, iR + 2, ka, 2 * zg * math.sqrt(ka * m / 2))
        add_spring(iL + 3, iR + 3, kt, 2 * zg * math.sqrt(kt * inertia / 2))
        if g.torque != 0.0:
            sides = _sides(g.torque_side)
            for j in sides:
                f[index[(g.name, HALVES[j])] + 3] += g.spin_sign * g.torque / len(sides)
        if g.load_stiffness > 0.0:
            sides = _sides(g.load_side)
            kk = g.load_stiffness / len(sides)
            cc = 2 * model.load_damping_ratio * math.sqrt(g.load_stiffness * 2 * inertia) / len(sides)
            idx = [index[(g.name, HALVES[j])] + 3 for j in sides]
            for i in idx:
                add_spring(i, None, kk, cc)
            load_rows.append((g.name, idx, kk, cc))

    omega = model.spin_speeds()
    phases = mesh_phases(model)
    f_mesh = model.mesh_frequency_hz()
    rows, normals, kmean, cm, jbn, tables, ph0, ecc, labels, dte_rows = [], [], [], [], [], [], [], [], [], []
    geoms, table_cache = {}, {}
    grid = np.arange(table_points + 1) / table_points
    for msh in model.meshes:
        a, b = model.gear(msh.driver), model.gear(msh.driven)
        geom = pair_geometry(msh.pair)
        geoms[msh.name] = geom
        iso = iso6336_stiffness(msh.pair, torque=msh.pinion_torque, geometry=geom)
        k0 = iso.k_mean * msh.stiffness_scale
        ec = np.subtract(b.position, a.position)
        cb = math.cos(geom.beta_b)
        rba, rbb = a.base_radius, b.base_radius
        for j, h in enumerate(HALVES):
            hand_a = a.gear.hand_left * (1 if j == 0 else -1)
            nvec = tooth_normal(geom, hand_a, center_direction=ec, drive_sign=a.spin_sign)
            ia, ib = index[(a.name, h)], index[(b.name, h)]
            row = np.zeros(n)
            row[ia:ia + 3] += nvec
            row[ib:ib + 3] -= nvec
            row[ia + 3] += cb * a.spin_sign * rba
            row[ib + 3] -= cb * b.spin_sign * rbb
            drow = np.zeros(n)
            drow[ia + 3] = a.spin_sign * rba
            drow[ib + 3] = -b.spin_sign * rbb
            rows.append(row)
            dte_rows.append(drow)
            normals.append(nvec)
            kmean.append(k0)
            me = 1.0 / ((cb * rba) ** 2 / a.half_inertia + (cb * rbb) ** 2 / b.half_inertia)
            cm.append(2 * model.mesh_damping_ratio * math.sqrt(k0 * me))
            jbn.append(msh.pair.backlash * math.cos(geom.alpha_wt) * cb)
            phase = phases[msh.name] + (msh.stagger if j == 1 else 0.0)
            ph0.append(phase)
            if model.stiffness == "slices":
                # the slices' hand is the axial sign of the tooth normal (contact lines ⟂ n); the total of a
                # half does not depend on it (slices symmetric about the half centre), so equal meshes share
                key = (geom.eps_alpha, geom.eps_beta, geom.p_bt, geom.face_width, k0)
                if key not in table_cache:
                    hs = HelixSlices(geom, model.n_slices, k0, 1 if nvec[2] > 0 else -1, 0.0, model.stiffness_shape)
                    table_cache[key] = hs.total(grid)
                tables.append(table_cache[key])
            else:
                tables.append(np.full(table_points + 1, k0))
            terms = []
            for gg, sgn in ((a, 1.0), (b, -1.0)):
                if gg.eccentricity > 0:
                    terms.append((sgn * gg.eccentricity, gg.spin_sign * omega[gg.name], gg.eccentricity_phase, nvec))
            ecc.append(terms)
            labels.append((msh.name, h))
    return Assembled(model=model, n_dof=n, mass=mass, K_lin=K, C_lin=C, force=f, G=np.array(rows),
                     normals=np.array(normals), k_mean=np.array(kmean), c_mesh=np.array(cm), j_bn=np.array(jbn),
                     k_table=np.array(tables), phase0=np.array(ph0), f_mesh=f_mesh, ecc=ecc, labels=labels,
                     dte_rows=np.array(dte_rows), index=index, omega=omega, bearings=bearings,
                     load_rows=load_rows, geom=geoms)


def _ecc(asm: Assembled, t: float):
    """Eccentricity contribution to δ and δ̇ of each half mesh at time t [m, m/s]."""
    e = np.zeros(len(asm.ecc))
    ed = np.zeros(len(asm.ecc))
    for i, terms in enumerate(asm.ecc):
        for amp, w, ph, nv in terms:
            c, s = math.cos(w * t + ph), math.sin(w * t + ph)
            e[i] += amp * (c * nv[0] + s * nv[1])
            ed[i] += amp * w * (-s * nv[0] + c * nv[1])
    return e, ed


def _k_at(asm: Assembled, t: float) -> np.ndarray:
    npts = asm.k_table.shape[1] - 1
    ph = (asm.phase0 + asm.f_mesh * t) % 1.0
    x = ph * npts
    i = np.minimum(x.astype(int), npts - 1)
    w = x - i
    r = np.arange(len(ph))
    return asm.k_table[r, i] * (1 - w) + asm.k_table[r, i + 1] * w


# ---------------------------------------------------------------------------- static solution
@dataclass
class StaticSolution:
    """Static deflection with the mean mesh stiffness, all drive flanks in contact."""

    q: np.ndarray                # (n,) [m, rad]
    mesh_force: dict             # (pair, half) → F [N]
    mesh_deflection: dict        # (pair, half) → δ [m]
    bearing_force: dict          # bearing → (Fx, Fy, Fz) on the housing [N]
    load_torque: dict            # gear → load-spring torque [N·m]


def static_solution(model_or_asm) -> StaticSolution:
    """Solve (K_lin + Σ k_mean g gᵀ) q = f directly (linear; checks the drive-flank contact)."""
    asm = model_or_asm if isinstance(model_or_asm, Assembled) else assemble(model_or_asm)
    K = asm.K_lin + (asm.G.T * asm.k_mean) @ asm.G
    q = np.linalg.solve(K, asm.force)
    delta = asm.G @ q
    if np.any(delta <= 0):
        bad = [asm.labels[i] for i in np.flatnonzero(delta <= 0)]
        raise ParameterError("torque", [g.torque for g in asm.model.gears],
                             f"static drive-flank contact lost at {bad}: check the torque senses")
    return StaticSolution(
        q=q,
        mesh_force={lab: float(asm.k_mean[i] * delta[i]) for i, lab in enumerate(asm.labels)},
        mesh_deflection={lab: float(delta[i]) for i, lab in enumerate(asm.labels)},
        bearing_force={b[0]: (b[2] * q[b[1]], b[3] * q[b[1] + 1], b[4] * q[b[1] + 2]) for b in asm.bearings},
        load_torque={name: float(sum(k * q[i] for i in idx)) for name, idx, k, _ in asm.load_rows})


# ---------------------------------------------------------------------------- time integration
def _contact_state(delta, jbn):
    """Contact state of every half mesh from its deflection δ [m] and normal backlash [m]: 1 drive flank,
    −1 back flank, 0 open."""
    return np.where(delta > 0, 1, np.where(delta < -jbn, -1, 0))


def _mesh_force(k, c, delta, ddot, jbn, use_backlash):
    """Piecewise force law and contact state (1 drive, −1 back, 0 open)."""
    if not use_backlash:
        return k * delta + c * ddot, np.ones_like(delta, dtype=int)
    state = _contact_state(delta, jbn)
    fk = np.where(state == 1, k * delta, np.where(state == -1, k * (delta + jbn), 0.0))
    return fk + (state != 0) * c * ddot, state


def simulate(model: PowerSplitModel, t_end: float, steps_per_mesh: int = 64, *, record_from: float = 0.0,
             q0: np.ndarray | None = None, quiet: bool = True, asm: Assembled | None = None) -> Results:
    """Integrate the lumped model with the Newmark average-acceleration rule (fixed step, implicit).

    Parameters
    ----------
    model : the train
    t_end : end time [s]
    steps_per_mesh : time steps per mesh period [-] (dt = 1 / (f_m · steps_per_mesh))
    record_from : first time written to the results [s] (earlier steps are the transient)
    q0 : initial displacement [m, rad]; ``None`` = the static solution with mean stiffness (velocity 0)
    quiet : no progress bar
    asm : a precomputed :func:`assemble` of ``model`` (optional)

    The piecewise-linear contact law is resolved per step by re-solving until the contact states of the
    half meshes repeat (at most 20 passes).
    """
    import time as _time

    check_real("t_end", t_end, 0.0, 1e3, lo_open=True, unit="s")
    check_int("steps_per_mesh", steps_per_mesh, 8, 10000)
    check_real("record_from", record_from, 0.0, t_end, hi_open=True, unit="s")
    wall0 = _time.perf_counter()
    asm = asm or assemble(model)
    n, M = asm.n_dof, asm.mass
    dt = 1.0 / (asm.f_mesh * steps_per_mesh)
    nsteps = int(math.ceil(t_end / dt))
    q = static_solution(asm).q.copy() if q0 is None else np.asarray(q0, float).copy()
    if q.shape != (n,):
        raise ParameterError("q0", q.shape, f"must have shape ({n},)")
    v = np.zeros(n)
    G, jbn, cm, use_bl = asm.G, asm.j_bn, asm.c_mesh, model.backlash

    def mesh_terms(t, q, v):
        k = _k_at(asm, t)
        e, ed = _ecc(asm, t)
        delta = G @ q + e
        F, st = _mesh_force(k, cm, delta, G @ v + ed, jbn, use_bl)
        return k, e, ed, delta, F, st

    k, e, ed, delta, F, state = mesh_terms(0.0, q, v)
    acc = (asm.force - asm.C_lin @ v - asm.K_lin @ q - G.T @ F) / M
    beta, gamma = 0.25, 0.5
    a0, a1, a2, a3 = 1 / (beta * dt**2), gamma / (beta * dt), 1 / (beta * dt), 1 / (2 * beta) - 1
    a4, a5 = gamma / beta - 1, dt / 2 * (gamma / beta - 2)
    i_rec = int(math.ceil(record_from / dt - 1e-9))
    nrec = nsteps + 1 - i_rec
    Q = np.empty((nrec, n))
    V = np.empty((nrec, n))
    FM = np.empty((nrec, len(G)))
    DL = np.empty((nrec, len(G)))
    T = np.empty(nrec)
    if i_rec == 0:
        Q[0], V[0], FM[0], DL[0], T[0] = q, v, F, delta, 0.0
    bar = None
    if not quiet:
        from tqdm.auto import tqdm

        bar = tqdm(total=nsteps, desc="power split", unit="step")
    newton_total, nonconv = 0, 0
    base = asm.K_lin + np.diag(a0 * M) + a1 * asm.C_lin
    GT = G.T.copy()
    has_ecc = any(asm.ecc)
    zero_m = np.zeros(len(G))
    for step in range(1, nsteps + 1):
        t = step * dt
        k = _k_at(asm, t)
        e, ed = _ecc(asm, t) if has_ecc else (zero_m, zero_m)
        w = a1 * q + a4 * v + a5 * acc
        rhs0 = asm.force + M * (a0 * q + a2 * v + a3 * acc) + asm.C_lin @ w
        Gw = G @ w
        st = state.copy()
        for it in range(20):
            act = (st != 0).astype(float) if use_bl else np.ones(len(G))
            kk, cc = k * act, cm * act
            off = np.where(st == -1, jbn, 0.0) if use_bl else zero_m
            lhs = base + (GT * (kk + a1 * cc)) @ G
            rhs = rhs0 + GT @ (cc * Gw - kk * (e + off) - cc * ed)
            qn = np.linalg.solve(lhs, rhs)
            dn = G @ qn + e
            newton_total += 1
            st_new = _contact_state(dn, jbn) if use_bl else st
            if np.array_equal(st_new, st):
                break
            st = st_new
        else:
            nonconv += 1
        an = a0 * (qn - q) - a2 * v - a3 * acc
        vn = v + dt * ((1 - gamma) * acc + gamma * an)
        q, v, acc, state = qn, vn, an, st
        if step >= i_rec:
            r = step - i_rec
            delta = G @ q + e
            F, _ = _mesh_force(k, cm, delta, G @ v + ed, jbn, use_bl)
            Q[r], V[r], FM[r], DL[r], T[r] = q, v, F, delta, t
        if bar is not None and step % 200 == 0:
            bar.update(200)
    if bar is not None:
        bar.update(nsteps - bar.n)      # the last nsteps % 200 steps: the bar ends at its total
        bar.close()
    status, message = "ok", ""
    if not np.all(np.isfinite(Q)):
        status, message = "failed", "non-finite state"
    elif nonconv:
        message = f"warning: contact iteration not converged in {nonconv} steps"
    ch = _channels(asm, T, Q, V, FM, DL)
    w_in = asm.omega[model.input_gear]
    meta = {"model": "gearbox_mbs.reduced.power_split", "status": status, "message": message,
            "scenario": {"speed_rpm": model.input_speed_rpm}, "steady_start": record_from,
            "shaft_speed_ratios": {g: w / w_in for g, w in asm.omega.items()},
            "input_gear": model.input_gear,
            "input_speed_rpm": model.input_speed_rpm, "mesh_frequency_hz": asm.f_mesh,
            "shaft_frequencies_hz": {g: w / (2 * math.pi) for g, w in asm.omega.items()},
            "dt_s": dt, "steps_per_mesh": steps_per_mesh, "t_end_s": t_end, "record_from_s": record_from,
            "integrator": "Newmark average acceleration, fixed step, contact-state iteration",
            "stiffness": model.stiffness, "n_slices": model.n_slices, "backlash": model.backlash,
            "mesh_phase0_cycles": {f"{p}.{h}": float(asm.phase0[i]) for i, (p, h) in enumerate(asm.labels)},
            "k_mean_n_per_m": {f"{p}.{h}": float(asm.k_mean[i]) for i, (p, h) in enumerate(asm.labels)},
            "gravity_m_per_s2": list(model.gravity)}
    stats = {"steps": nsteps, "contact_passes": newton_total, "wall_time_s": _time.perf_counter() - wall0}
    return Results(time=T, channels=ch, metadata=meta, status=status, stats=stats)


def _channels(asm: Assembled, T, Q, V, FM, DL) -> dict:
    ch = {}
    for i, (p, h) in enumerate(asm.labels):
        ch[f"mesh_force.{p}.{h}"] = FM[:, i]
        for c, comp in enumerate("xyz"):
            ch[f"mesh_force_{comp}.{p}.{h}"] = FM[:, i] * asm.normals[i, c]
        ch[f"mesh_deflection.{p}.{h}"] = DL[:, i]
        ch[f"dte.{p}.{h}"] = Q @ asm.dte_rows[i]
    for name, i0, kx, ky, kz, cx, cy, cz in asm.bearings:
        ch[f"bearing_force.{name}.x"] = kx * Q[:, i0] + cx * V[:, i0]
        ch[f"bearing_force.{name}.y"] = ky * Q[:, i0 + 1] + cy * V[:, i0 + 1]
        ch[f"bearing_force.{name}.z"] = kz * Q[:, i0 + 2] + cz * V[:, i0 + 2]
    for g in asm.model.gears:
        for h in HALVES:
            i0 = asm.index[(g.name, h)]
            ch[f"centre.{g.name}.{h}.x"] = Q[:, i0]
            ch[f"centre.{g.name}.{h}.y"] = Q[:, i0 + 1]
        iL, iR = asm.index[(g.name, "L")] + 3, asm.index[(g.name, "R")] + 3
        ch[f"speed.{g.name}"] = g.spin_sign * asm.omega[g.name] + 0.5 * (V[:, iL] + V[:, iR])
        if g.torque != 0.0:
            ch[f"torque.{g.name}"] = np.full(len(T), g.torque)
    for name, idx, k, c in asm.load_rows:
        sgn = asm.model.gear(name).spin_sign
        ch[f"torque.{name}"] = sgn * sum(k * Q[:, i] + c * V[:, i] for i in idx)
    ch["vibration_energy"] = 0.5 * (V**2 * asm.mass).sum(axis=1)
    return ch


def natural_frequencies(model_or_asm, n: int | None = None) -> np.ndarray:
    """Undamped natural frequencies with the mean mesh stiffness, drive flanks in contact [Hz] (ascending)."""
    from scipy.linalg import eigh

    asm = model_or_asm if isinstance(model_or_asm, Assembled) else assemble(model_or_asm)
    K = asm.K_lin + (asm.G.T * asm.k_mean) @ asm.G
    w2 = eigh(K, np.diag(asm.mass), eigvals_only=True)
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2 * math.pi)
    return f if n is None else f[:n]
