"""Static load distribution of a herringbone (or helical) pair: unilateral slice contact, solved exactly.

Rigid gear bodies, elastic slices. The pinion is turned by θ1 against a held gear; x = r_b1 θ1 is the
rigid approach along the transverse line of action (the static transmission error) [m], and for a
floating (axially free) pinion w is its axial shift relative to the gear [m]. With the slice normals
n = cos β_b t + s sin β_b e_z (s = ``HelixSlices.hand``, the axial sign of the half's normal,
−(helix hand of its pinion half) · drive sign, opposite on the two halves) the compression of slice j of
half h and its force are

    δ_hj = cos β_b x + s_h sin β_b w − g_hj,        F_hj = k_hj max(δ_hj, 0)

(g from :mod:`gearbox_mbs.geometry.deviations`). Equilibrium of the pinion torque T1 and, if floating,
of the axial forces:

    r_b1 cos β_b Σ F = T1,        sin β_b Σ_h s_h Σ_j F_hj = 0   (so both halves carry T1/2 exactly).

These are the stationarity conditions of the convex piecewise-quadratic energy
Π(x, w) = ½ Σ k max(δ, 0)² − (T1 / r_b1) x, minimised by a semismooth (active-set) Newton method with
a backtracking line search; once the active set no longer changes the Newton step is exact, so the
balance holds to rounding. Without float w is fixed (``axial_shift``, default 0) and the axial force
is left to the bearings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import ParameterError, check_bool, check_choice, check_int, check_real
from gearbox_mbs.geometry.deviations import slice_gap
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.inputs.gears import GearPair


@dataclass(frozen=True)
class LoadDistribution:
    """Static load distribution at one mesh position.

    Attributes
    ----------
    halves : names of the halves ('L', 'R') or ('L',)
    zeta : (S,) axial slice centres of each half [m]
    forces : half → (S,) slice normal forces [N]
    stiffness : half → (S,) slice stiffnesses used [N/m]
    gap : half → (S,) slice gaps used [m]
    share : half → fraction of the total normal force [-]
    total_force : Σ F along the normals [N]
    axial_force : net axial force of the pinion on the gear Σ s sin β_b F [N] (n is the direction of the
        force on the gear; the pinion feels the opposite; 0 when floating)
    approach : rigid approach x along the transverse line of action = static TE [m]
    axial_shift : w, axial pinion shift relative to the gear [m]
    mesh_phase : mesh phase used [cycles] (nan = phase-mean stiffness)
    iterations : Newton iterations
    """

    halves: tuple
    zeta: np.ndarray
    forces: dict
    stiffness: dict
    gap: dict
    share: dict
    total_force: float
    axial_force: float
    approach: float
    axial_shift: float
    mesh_phase: float
    iterations: int

    def peak_load_factor(self, half: str) -> float:
        """Face load factor of a half: max slice force / mean slice force [-] (ISO K_Hβ-like)."""
        f = self.forces[half]
        return float(f.max() / f.mean()) if f.mean() > 0 else float("nan")


def _solve(k, a, g, rhs, free, u0, max_iter=100):
    """Minimise ½ Σ k max(a·u − g, 0)² − rhs·u over the free components of u (others held at u0)."""
    u = np.array(u0, float)
    af = a[:, free]

    def energy(v):
        d = a @ v - g
        return 0.5 * np.sum(k * np.maximum(d, 0.0) ** 2) - rhs @ v

    # start with every slice in contact
    h = (af.T * k) @ af
    r = rhs[free] - af.T @ (k * (a @ u - g))
    u[free] += np.linalg.lstsq(h, r, rcond=None)[0]
    for it in range(1, max_iter + 1):
        d = a @ u - g
        act = d > 0.0
        fk = k[act] * d[act]
        grad = af[act].T @ fk - rhs[free]
        # Π is C¹ and convex: a vanishing gradient is the optimum (rounding of Σ k δ ~ 1e-16 · Σ|k δ|)
        scale = max(np.abs(rhs[free]).max(), (np.abs(af[act]).T @ np.abs(fk)).max() if act.any() else 0.0, 1e-300)
        if np.abs(grad).max() <= 1e-12 * scale:
            return u, it
        h = (af[act].T * k[act]) @ af[act]
        if act.any() and np.linalg.matrix_rank(h) == free.sum():
            step = np.linalg.solve(h, -grad)
        else:  # no (or too little) contact yet: move along the load until slices engage
            kk = max(k.max(), 1.0)
            step = -grad / (kk * max(len(k), 1))
        e0, slope, t = energy(u), grad @ step, 1.0
        trial = u.copy()
        while t > 1e-12:
            trial[free] = u[free] + t * step
            if energy(trial) <= e0 + 1e-4 * t * slope + 1e-13 * abs(e0):
                break
            t *= 0.5
        u = trial
    raise ParameterError("load_distribution", "no convergence",
                         f"active-set Newton did not settle within {max_iter} iterations")


def static_load_distribution(slices, torque: float, devs=(), mesh_phase: float | None = None,
                             theta_pinion: float = 0.0, theta_gear: float | None = None,
                             floating: bool | None = None, axial_shift: float = 0.0,
                             drive_sign: int = 1) -> LoadDistribution:
    """Solve the unilateral slice contact of both halves for a pinion torque.

    Parameters
    ----------
    slices : (left, right) :class:`HelixSlices` of a herringbone pair (from
        :func:`~gearbox_mbs.geometry.slices.herringbone_slices`) or one :class:`HelixSlices` (helical pair,
        half 'L')
    torque : pinion torque T1 [N·m], > 0 (drive flank)
    devs : :class:`HalfDeviation` list
    mesh_phase : mesh phase φ [cycles] for the time-varying slice stiffness; ``None`` = the phase-mean
        slice stiffness k_mean/S (gaps are then evaluated at φ = drive_sign z1 θ_pinion / (2π))
    theta_pinion, theta_gear : shaft angles for the rotating deviations [rad]; ``theta_gear=None`` =
        kinematic −θ_pinion z1/z2 (external) or +θ_pinion z1/z2 (internal)
    floating : axially free pinion (default True for a herringbone pair; a helical pair must be False)
    axial_shift : fixed axial shift w when not floating [m]
    drive_sign : sense of the pinion drive [-]
    """
    if isinstance(slices, HelixSlices):
        pairs = (("L", slices),)
    else:
        try:
            left, right = slices
        except (TypeError, ValueError):
            raise ParameterError("slices", slices, "must be a HelixSlices or a (left, right) pair of them") from None
        pairs = (("L", left), ("R", right))
    for name, sl in pairs:
        if not isinstance(sl, HelixSlices):
            raise ParameterError(f"slices[{name}]", type(sl).__name__, "must be a HelixSlices")
    if len(pairs) == 2:
        l, r = pairs[0][1], pairs[1][1]
        if l.geometry != r.geometry or l.n_slices != r.n_slices:
            raise ParameterError("slices", "(left, right)", "the two halves must share geometry and slice count")
        if l.hand == r.hand:
            raise ParameterError("slices", (l.hand, r.hand), "the halves of a herringbone pair need opposite hands")
    floating = (len(pairs) == 2) if floating is None else floating
    check_bool("floating", floating)
    if floating and len(pairs) == 1:
        raise ParameterError("floating", True, "a single helix cannot float axially (no axial balance)")
    check_real("torque", torque, 0.0, 1e9, lo_open=True, unit="N·m")
    check_choice("drive_sign", drive_sign, (1, -1))
    check_real("axial_shift", axial_shift, -0.1, 0.1, unit="m")
    check_real("theta_pinion", theta_pinion, -1e9, 1e9, unit="rad")
    devs = list(devs)  # read once per half; slice_gap checks the items

    geom = pairs[0][1].geometry
    if theta_gear is None:
        theta_gear = (1.0 if geom.internal else -1.0) * theta_pinion * geom.z1 / geom.z2
    phase_gap = drive_sign * geom.z1 * theta_pinion / (2.0 * math.pi) if mesh_phase is None else float(mesh_phase)
    cb, sb = math.cos(geom.beta_b), math.sin(geom.beta_b)

    ks, gs, rows = [], [], []
    for name, sl in pairs:
        if mesh_phase is None:
            k = np.full(sl.n_slices, sl.k_mean / sl.n_slices)
        else:
            k, _ = sl.stiffness(float(mesh_phase))
        g, _, _ = slice_gap(devs, name, sl, phase_gap, theta_pinion, theta_gear, drive_sign=drive_sign)
        ks.append(k)
        gs.append(g)
        rows.append(np.tile([cb, sl.hand * sb], (sl.n_slices, 1)))
    k, g, a = np.concatenate(ks), np.concatenate(gs), np.vstack(rows)
    rhs = np.array([torque / geom.rb1, 0.0])
    free = np.array([True, floating])
    u, iters = _solve(k, a, g, rhs, free, np.array([0.0, axial_shift]))
    d = a @ u - g
    f = k * np.maximum(d, 0.0)
    s = pairs[0][1].n_slices
    forces = {name: f[i * s:(i + 1) * s] for i, (name, _) in enumerate(pairs)}
    total = float(f.sum())
    return LoadDistribution(
        halves=tuple(n for n, _ in pairs), zeta=pairs[0][1].zeta,
        forces=forces, stiffness={n: ks[i] for i, (n, _) in enumerate(pairs)},
        gap={n: gs[i] for i, (n, _) in enumerate(pairs)},
        share={n: float(forces[n].sum() / total) for n in forces}, total_force=total,
        axial_force=float(sb * sum(sl.hand * forces[n].sum() for n, sl in pairs)),
        approach=float(u[0]), axial_shift=float(u[1]),
        mesh_phase=float("nan") if mesh_phase is None else float(mesh_phase), iterations=iters)


@dataclass(frozen=True)
class CycleLoadDistribution:
    """Static load distribution over one mesh cycle.

    Attributes
    ----------
    mesh_phase : (P,) phases [cycles]
    approach : (P,) static TE x(φ) along the transverse line of action [m]
    axial_shift : (P,) axial shift w(φ) [m]
    share : half → (P,) load share [-]
    mean_forces : half → (S,) slice forces averaged over the cycle [N]
    zeta : (S,) slice centres [m]
    """

    mesh_phase: np.ndarray
    approach: np.ndarray
    axial_shift: np.ndarray
    share: dict
    mean_forces: dict
    zeta: np.ndarray

    @property
    def static_te_peak_to_peak(self) -> float:
        """Peak-to-peak static transmission error over the cycle [m]."""
        return float(np.ptp(self.approach))


def cycle_load_distribution(slices, torque: float, devs=(), n_phases: int = 32, theta_pinion: float = 0.0,
                            floating: bool | None = None, drive_sign: int = 1) -> CycleLoadDistribution:
    """:func:`static_load_distribution` at ``n_phases`` equidistant mesh phases of one cycle, with the
    pinion angle advancing θ_pinion + d 2π φ / z1 (d = ``drive_sign``; the gear follows kinematically).

    Parameters
    ----------
    slices, devs, floating, drive_sign : as :func:`static_load_distribution`
    torque : pinion torque T1 [N·m]
    n_phases : number of mesh phases over the cycle [-]
    theta_pinion : pinion angle at φ = 0 [rad]
    """
    n = check_int("n_phases", n_phases, 1, 100000)
    sl0 = slices if isinstance(slices, HelixSlices) else slices[0]
    z1 = sl0.geometry.z1
    phases = np.arange(n) / n
    res = [static_load_distribution(slices, torque, devs,
                                    mesh_phase=p + drive_sign * z1 * theta_pinion / (2 * math.pi),
                                    theta_pinion=theta_pinion + drive_sign * 2 * math.pi * p / z1, floating=floating,
                                    drive_sign=drive_sign) for p in phases]
    halves = res[0].halves
    return CycleLoadDistribution(
        mesh_phase=phases, approach=np.array([r.approach for r in res]),
        axial_shift=np.array([r.axial_shift for r in res]),
        share={h: np.array([r.share[h] for r in res]) for h in halves},
        mean_forces={h: np.mean([r.forces[h] for r in res], axis=0) for h in halves}, zeta=res[0].zeta)


def pair_load_distribution(pair: GearPair, torque: float, devs=(), n_slices: int = 20, shape: str = "smooth",
                           stagger: float = 0.0, mesh_phase: float | None = None, floating: bool | None = None,
                           theta_pinion: float = 0.0) -> LoadDistribution:
    """Convenience: slices of a herringbone ``pair`` (ISO k_mean at ``torque``) and its load distribution.

    ``torque`` [N·m], ``n_slices`` [-], ``shape``, ``stagger`` [cycles] as :func:`herringbone_slices`;
    ``devs``, ``mesh_phase`` [cycles], ``floating``, ``theta_pinion`` [rad] as :func:`static_load_distribution`.
    """
    slices = herringbone_slices(pair, n_slices, stagger=stagger, shape=shape, torque=torque)
    return static_load_distribution(slices, torque, devs, mesh_phase=mesh_phase, theta_pinion=theta_pinion,
                                    floating=floating)
