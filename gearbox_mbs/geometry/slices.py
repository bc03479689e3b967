"""Thin-slice time-varying mesh stiffness of one helix half (pure numpy, analytic derivatives).

Model
-----
A helix half of face width b is cut into S slices of width b/S with axial centres ζ_j (relative to the
half centre). Each slice is a spur-like strip: along the path of contact a tooth pair enters every
base pitch and stays for ε_α base pitches. With the mesh phase φ = d z1 θ1 / (2π) [cycles] (θ1 = pinion
rotation angle about +z, d = drive sense ±1, so φ grows with time and the contact moves along +t) the position of tooth pair m on the path of contact, in base pitches from the start of
contact, is u_m = frac(φ) + m, m = 0, 1, …, and the pair contributes the single-pair stiffness shape
f(u) (zero outside [0, ε_α]). Per unit of strip width the stiffness is

    F(x) = Σ_m f(frac(x) + m)          (the periodic sum, period 1 cycle)

The helix shifts the phase of a point at axial position ζ by −s ζ tan β_b / p_bt cycles (s = ±1, see
``hand``), so one full half spans ε_β = b tan β_b / p_bt cycles and one slice spans Δ = ε_β / S cycles.
The stiffness of slice j is the exact strip integral (the contact line moves across the strip):

    k_j(φ) = k_s / Δ · ∫_{φ_j − Δ/2}^{φ_j + Δ/2} F(x) dx,   dk_j/dφ = k_s / Δ · [F(φ_j + Δ/2) − F(φ_j − Δ/2)]

with φ_j = φ − s ζ_j tan β_b / p_bt + phase_offset the phase at the slice centre. (``average=False``
uses the point value k_s F(φ_j) instead; for a spur pair Δ = 0 and both agree.) Because the slices tile
the face width exactly, the total of a half is the continuous thin-slice integral for any S: it is
constant when ε_β is an integer, whatever the shape. dk/dφ is finite even for the 'constant' shape (the
contact line enters a strip gradually); the point version needs the 'smooth' shape for a finite dk/dφ.

Normalisation: k_s = k_mean / (S ∫f), so the mean of every slice over a mesh cycle is k_mean / S and the
mean of the half is k_mean, by default the ISO 6336-1 mesh stiffness of that half along the tooth
normal, c_γα · b / cos²β_b (ISO's c_γα · b is transverse; see gearbox_mbs.geometry.iso6336).

Single-pair shapes (u in base pitches, A = ∫ f du)
    'constant' : f = 1 on [0, ε_α] (the classic rectangular-wave model), A = ε_α.
    'smooth'   : f = 1 on [r, ε_α − r] with sin² ramps of length r at entry and exit,
                 f = sin²(π u / (2 r)) for u < r (mirror at exit), C¹, A = ε_α − r.
The default ramp r = (ε_α − 1)/4 makes the plateau consistent with ISO 6336-1 (9.4): there the
mean mesh stiffness is c_γα = c′ (0.75 ε_α + 0.25) with c′ the single-pair stiffness; with
A = ε_α − r = 0.75 ε_α + 0.25 the plateau of the single-pair shape is exactly c′ · b / S per slice.
(It is clipped to [0.02, ε_α/2].) Reduced single-pair stiffness at tooth entry and exit, giving a
smooth rather than rectangular mesh stiffness, is the picture of Cai (1995, ASME J. Mech. Des. 117,
460–469) for helical pairs; the sin² ramp here is a simple C¹ stand-in, not Cai's function.

Sign of the helix shift: ``hand`` s is the sign of the axial component of the tooth normal of the half,
n = cos β_b t + s sin β_b e_z, exactly as passed to / returned by
:func:`gearbox_mbs.geometry.involute.tooth_normal` (t = transverse line of action). The contact line of
a tooth pair lies in the plane of action (spanned by t and e_z) on the flank, hence perpendicular to n:
its direction is −s sin β_b t + cos β_b e_z, i.e. the roll position along t of one pair changes by
−s tan β_b per unit of axial length, and the mesh phase at ζ is φ − s ζ tan β_b / p_bt. Using the same
s for the normal and for the slices therefore keeps the contact lines perpendicular to the normal.
(Physically, for a right-hand pinion turning counter-clockwise about +z the tooth section at +ζ is
rotated forward by ζ tan β_b / r_b1, so it engages earlier: phase +ζ tan β_b / p_bt, i.e. s = −1 and a
force on the gear towards −z — a right-hand screw turned counter-clockwise appears to move towards −z.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gearbox_mbs.errors import ParameterError, check_bool, check_choice, check_int, check_real
from gearbox_mbs.geometry.involute import PairGeometry, pair_geometry, tooth_normal
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.inputs.gears import GearPair, as_helical

SHAPES = ("constant", "smooth")


def normal_sign(geometry: PairGeometry, hand: int, drive_sign: int = 1) -> int:
    """Axial sign s of :func:`~gearbox_mbs.geometry.involute.tooth_normal` for a pinion half of hand
    ``hand`` driven in the sense ``drive_sign`` (the ``hand`` argument of :class:`HelixSlices`)."""
    nz = tooth_normal(geometry, hand, drive_sign=drive_sign)[2]
    return 1 if nz > 0 else -1


def iso_ramp(eps_alpha: float) -> float:
    """Default entry/exit ramp r = (ε_α − 1)/4 [base pitches], clipped to [0.02, ε_α/2] (see module doc)."""
    return float(min(max(0.25 * (eps_alpha - 1.0), 0.02), 0.5 * eps_alpha))


class _Shape:
    """Single-pair stiffness shape f(u) on [0, ε_α], its derivative and cumulative integral."""

    def __init__(self, kind: str, eps_alpha: float, ramp: float):
        self.kind, self.ea, self.r = kind, float(eps_alpha), float(ramp)
        self.area = self.ea if kind == "constant" else self.ea - self.r
        self.n_terms = int(math.ceil(self.ea)) + 1

    def f(self, u):
        u = np.asarray(u, float)
        ea, r = self.ea, self.r
        if self.kind == "constant":
            return ((u >= 0.0) & (u <= ea)).astype(float)
        v = np.minimum(u, ea - u)  # distance to the nearer end (< 0 outside)
        return np.where(v < r, np.sin((0.5 * math.pi / r) * np.clip(v, 0.0, r)) ** 2, 1.0)

    def df(self, u):
        u = np.asarray(u, float)
        ea, r = self.ea, self.r
        if self.kind == "constant":
            return np.zeros_like(u)
        v = np.minimum(u, ea - u)
        d = (0.5 * math.pi / r) * np.sin((math.pi / r) * np.clip(v, 0.0, r))
        return np.where((v > 0.0) & (v < r), np.where(u <= 0.5 * ea, d, -d), 0.0)

    def _ramp_int(self, v):
        """∫_0^v f from the nearer end for v ≥ 0: ramp part plus plateau beyond r."""
        r = self.r
        vc = np.minimum(v, r)
        return 0.5 * vc - r / (2.0 * math.pi) * np.sin((math.pi / r) * vc) + (v - vc)

    def cum(self, u):
        """I(u) = ∫_0^u f, constant (= area) beyond ε_α, zero below 0."""
        u = np.clip(np.asarray(u, float), 0.0, self.ea)
        if self.kind == "constant":
            return u
        ea = self.ea
        return np.where(u <= 0.5 * ea, self._ramp_int(u), self.area - self._ramp_int(ea - u))

    # periodic sums over the pairs in contact (x may be any real array)
    def periodic(self, x):
        fr = x - np.floor(x)
        return sum(self.f(fr + m) for m in range(self.n_terms))

    def periodic_d(self, x):
        fr = x - np.floor(x)
        return sum(self.df(fr + m) for m in range(self.n_terms))

    def periodic_cum_frac(self, fr):
        """P(fr) = ∫_0^fr F for fr in [0, 1); ∫_0^x F = area · floor(x) + P(frac x)."""
        return sum(self.cum(fr + m) - self.cum(float(m)) for m in range(self.n_terms))

    def window(self, a, b):
        """∫_a^b F(x) dx for arrays a ≤ b (exact, also for windows longer than a cycle)."""
        fa, fb = np.floor(a), np.floor(b)
        return self.area * (fb - fa) + self.periodic_cum_frac(b - fb) - self.periodic_cum_frac(a - fa)


@dataclass(frozen=True)
class HelixSlices:
    """Thin-slice time-varying mesh stiffness of one helix half (see the module docstring).

    Parameters
    ----------
    geometry : :class:`PairGeometry` of the mesh (one helix; its ``face_width`` is the half's b [m])
    n_slices : number of slices S [-], 1…2000
    k_mean : mean mesh stiffness of this half over a mesh cycle [N/m]; ``None`` is not accepted here
        (use :meth:`HelixSlices.from_pair` for the ISO 6336-1 default c_γα b / cos²β_b)
    hand : sign s = ±1 of the axial component of this half's tooth normal n = cos β_b t + s sin β_b e_z
        (as in :func:`~gearbox_mbs.geometry.involute.tooth_normal`); the slice phase shifts by
        −s ζ tan β_b / p_bt [-]
    phase_offset : extra mesh-phase offset of this half [cycles] (herringbone stagger)
    shape : single-pair stiffness shape, 'constant' or 'smooth'
    ramp : entry/exit ramp of the 'smooth' shape [base pitches], 0 < r ≤ ε_α/2; ``None`` =
        :func:`iso_ramp` ((ε_α − 1)/4, ISO-consistent plateau c′)
    average : True = exact strip integral over each slice (default); False = point value at the centre
    """

    geometry: PairGeometry
    n_slices: int = 20
    k_mean: float | None = None
    hand: int = 1
    phase_offset: float = 0.0
    shape: str = "smooth"
    ramp: float | None = None
    average: bool = True
    _shape: _Shape = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.geometry, PairGeometry):
            raise ParameterError("geometry", type(self.geometry).__name__, "must be a PairGeometry")
        check_int("n_slices", self.n_slices, 1, 2000)
        object.__setattr__(self, "n_slices", int(self.n_slices))
        if self.k_mean is None:
            raise ParameterError("k_mean", None, "must be given in N/m (HelixSlices.from_pair uses ISO 6336-1 c_γα·b/cos²β_b)")
        check_real("k_mean", self.k_mean, 0.0, 1e14, lo_open=True, unit="N/m")
        check_choice("hand", self.hand, (1, -1))
        check_real("phase_offset", self.phase_offset, -1e3, 1e3, unit="cycles")
        check_choice("shape", self.shape, SHAPES)
        ea = self.geometry.eps_alpha
        if self.ramp is None:
            object.__setattr__(self, "ramp", iso_ramp(ea))
        else:
            check_real("ramp", self.ramp, 0.0, 0.5 * ea, lo_open=True, unit="base pitches (0 < r ≤ ε_α/2)")
        check_bool("average", self.average)
        object.__setattr__(self, "_shape", _Shape(self.shape, ea, float(self.ramp)))

    @classmethod
    def from_pair(cls, pair: GearPair, n_slices: int = 20, hand: int | None = None, phase_offset: float = 0.0,
                  shape: str = "smooth", ramp: float | None = None, torque: float | None = None,
                  average: bool = True) -> "HelixSlices":
        """Slices of one helix of ``pair`` with k_mean = ISO 6336-1 c_γα · b / cos²β_b (low-load corrected for
        ``torque`` [N·m] if given); ``hand`` defaults to the axial sign of
        ``tooth_normal(geometry, pinion hand)`` (the left half's for a herringbone pinion, drive +1); the
        other arguments as :class:`HelixSlices` (``n_slices`` [-], ``phase_offset`` [cycles], ``ramp`` [base
        pitches])."""
        geom = pair_geometry(pair)
        k = iso6336_stiffness(pair, torque=torque, geometry=geom).k_mean
        if hand is None:
            hand = normal_sign(geom, as_helical(pair.pinion).hand, 1)
        return cls(geom, n_slices, k, hand, phase_offset, shape, ramp, average)

    # ---------------------------------------------------------------- geometry of the slices
    @property
    def face_width(self) -> float:
        """Face width of the half b [m]."""
        return self.geometry.face_width

    @property
    def width(self) -> float:
        """Width of one slice b / S [m]."""
        return self.face_width / self.n_slices

    @property
    def zeta(self) -> np.ndarray:
        """Axial slice centres relative to the half centre, (S,) [m], increasing."""
        s = self.n_slices
        return (np.arange(s) + 0.5 - 0.5 * s) * self.width

    @property
    def phase_per_length(self) -> float:
        """Mesh-phase advance per axial length tan β_b / p_bt [cycles/m] (without the sign s)."""
        return math.tan(self.geometry.beta_b) / self.geometry.p_bt

    @property
    def slice_span(self) -> float:
        """Phase span of one slice Δ = ε_β / S [cycles]."""
        return self.width * self.phase_per_length

    @property
    def eps_beta(self) -> float:
        """Overlap ratio of the half b tan β_b / p_bt [-] (equals ISO ε_β = b sin β / (π m_n))."""
        return self.face_width * self.phase_per_length

    @property
    def k_single(self) -> float:
        """Slice scale k_s = k_mean / (S ∫f) [N/m]: the plateau single-pair stiffness of one slice."""
        return self.k_mean / (self.n_slices * self._shape.area)

    @property
    def peak_single_pair_stiffness_per_width(self) -> float:
        """Plateau single-pair stiffness per unit face width k_s S / b [N/m²] (ISO c′ for the default ramp)."""
        return self.k_single * self.n_slices / self.face_width

    # ---------------------------------------------------------------- stiffness
    def contact_centroid(self, mesh_phase) -> np.ndarray:
        """Stiffness-weighted mean position of the teeth in contact of every slice [base pitches from the
        start of contact]: Σ_m f(u_m) u_m / Σ_m f(u_m), u_m the tooth positions and f the single-pair stiffness
        shape (each pair's load share at a common deflection); shape of :meth:`slice_phase`."""
        sh = self._shape
        pj = self.slice_phase(mesh_phase)
        fr = pj - np.floor(pj)
        num = np.zeros_like(fr)
        den = np.zeros_like(fr)
        for m in range(sh.n_terms):
            w = sh.f(fr + m)
            num += w * (fr + m)
            den += w
        return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 0.5 * sh.ea)

    def slice_phase(self, mesh_phase) -> np.ndarray:
        """Mesh phase at each slice centre φ_j = φ − s ζ_j tan β_b / p_bt + offset, (S,) [cycles]
        (for an array of phases: shape (..., S))."""
        phi = np.asarray(mesh_phase, float)[..., None]
        return phi - self.hand * self.zeta * self.phase_per_length + self.phase_offset

    def _k(self, mesh_phase):
        phi = np.asarray(mesh_phase, float)
        phi = phi - np.floor(phi)  # periodic: keep the numbers small
        pj = self.slice_phase(phi)
        sh, ks, d = self._shape, self.k_single, self.slice_span
        if self.average and d > 1e-12:
            a, b = pj - 0.5 * d, pj + 0.5 * d
            k = ks / d * sh.window(a, b)
            dk = ks / d * (sh.periodic(b) - sh.periodic(a))
        else:
            k = ks * sh.periodic(pj)
            dk = ks * sh.periodic_d(pj)
        return k, dk

    def stiffness(self, mesh_phase: float):
        """Slice stiffnesses at mesh phase φ [cycles].

        Returns
        -------
        k : (S,) slice stiffness [N/m]
        dk_dphase : (S,) derivative dk_j/dφ [N/(m·cycle)] (multiply by z1/(2π) for d/dθ1 [N/(m·rad)])
        """
        if np.ndim(mesh_phase) != 0:
            raise ParameterError("mesh_phase", np.shape(mesh_phase), "must be a scalar (use total() for arrays)")
        return self._k(float(mesh_phase))

    def stiffness_table(self, mesh_phases) -> np.ndarray:
        """Slice stiffnesses (N, S) [N/m] at N mesh phases [cycles] (vectorised, for tabulation)."""
        phi = np.atleast_1d(np.asarray(mesh_phases, float))
        return self._k(phi[:, None] if phi.ndim == 1 else phi)[0].reshape(len(phi), self.n_slices)

    def total(self, mesh_phase):
        """Total mesh stiffness of the half Σ_j k_j [N/m] at one phase or an array of phases [cycles]."""
        k, _ = self._k(mesh_phase)
        return k.sum(axis=-1)

    def total_derivative(self, mesh_phase):
        """d(Σ_j k_j)/dφ [N/(m·cycle)] at one phase or an array of phases [cycles]."""
        _, dk = self._k(mesh_phase)
        return dk.sum(axis=-1)

    def fourier(self, n_harmonics: int = 10, n_samples: int = 8192):
        """Fourier series of the total over one mesh cycle:
        k(φ) ≈ mean + Σ_h [a_h cos(2π h φ) + b_h sin(2π h φ)], h = 1…n_harmonics.

        Returns (mean [N/m], a (n,) [N/m], b (n,) [N/m]) from ``n_samples`` equidistant samples.
        """
        n = check_int("n_harmonics", n_harmonics, 1, 1000)
        m = check_int("n_samples", n_samples, 2 * n + 2, 10**6)
        phi = np.arange(m) / m
        c = np.fft.rfft(self.total(phi)) / m
        return float(c[0].real), 2.0 * c[1:n + 1].real, -2.0 * c[1:n + 1].imag


def fourier_series(mean: float, a, b, mesh_phase):
    """Evaluate mean + Σ a_h cos(2π h φ) + b_h sin(2π h φ) at phases φ [cycles]."""
    phi = np.asarray(mesh_phase, float)[..., None]
    h = np.arange(1, len(a) + 1)
    return mean + (np.asarray(a) * np.cos(2 * np.pi * h * phi) + np.asarray(b) * np.sin(2 * np.pi * h * phi)).sum(-1)


def herringbone_slices(pair: GearPair, n_slices: int = 20, stagger: float = 0.0, shape: str = "smooth",
                       torque: float | None = None, ramp: float | None = None, drive_sign: int = 1,
                       average: bool = True) -> tuple[HelixSlices, HelixSlices]:
    """Slices of both halves of a herringbone pair.

    Parameters
    ----------
    pair : herringbone :class:`GearPair`
    n_slices : slices per half [-]
    stagger : mesh-phase offset of the right half relative to the left [cycles]; 0 = mirror-symmetric
        halves (apex aligned), 0.5 = half a base pitch staggered
    shape, ramp, average : see :class:`HelixSlices`
    torque : pinion torque [N·m] for the ISO low-load correction of k_mean (``None`` = none)
    drive_sign : +1 pinion drives turning counter-clockwise about +z, −1 the other sense [-]

    Returns
    -------
    (left, right) : :class:`HelixSlices` whose ``hand`` is the axial sign of
    ``tooth_normal(geometry, hand, drive_sign=drive_sign)`` of each half (opposite on the two halves);
    each has k_mean = ISO 6336-1 c_γα · b / cos²β_b of one helix (along the normal). The phase of each is referred to its own half
    centre.
    """
    if not isinstance(pair, GearPair) or not pair.is_herringbone:
        raise ParameterError("pair", type(pair.pinion).__name__ if isinstance(pair, GearPair) else pair,
                             "must be a GearPair of HerringboneGear")
    check_choice("drive_sign", drive_sign, (1, -1))
    check_real("stagger", stagger, -1e3, 1e3, unit="cycles")
    geom = pair_geometry(pair)
    k = iso6336_stiffness(pair, torque=torque, geometry=geom).k_mean
    s = normal_sign(geom, pair.pinion.hand_left, drive_sign)
    left = HelixSlices(geom, n_slices, k, s, 0.0, shape, ramp, average)
    right = HelixSlices(geom, n_slices, k, -s, float(stagger), shape, ramp, average)
    return left, right
