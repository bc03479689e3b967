"""Natural frequencies of the linear formulation: M q̈ + G(Ω) q̇ + K q = 0 about the nominal spin (numpy/scipy).

From the matrices of :func:`gearbox_mbs.mbs.linear_model.assemble_linear_model` (shafts, gear bodies, bearings,
housing, the drive as a torsional spring, the linear mesh springs at their mean stiffness). The gyroscopic matrix is linear
in the speed, so one assembly gives a whole Campbell diagram (:func:`campbell`). No spin softening or centrifugal
stiffening (the linear formulation has neither).
"""

from __future__ import annotations

import math

import numpy as np

from gearbox_mbs.fem.shaft_fe import NODE_DOF, PHI, UZ
from gearbox_mbs.frequency.modes import complex_modes


def natural_frequencies(model, speed_rpm: float | None = None, n_modes: int = 24, f_min: float = 1.0) -> dict:
    """Natural frequencies of a linear model (full FE system) at drive speed ``speed_rpm`` [1/min].

    Parameters
    ----------
    model : :class:`~gearbox_mbs.mbs.linear_model.LinearModel`; its matrices hold the meshes of law 'linear'
        at their mean stiffness (sliced meshes, nonlinear, are not in them)
    speed_rpm : drive speed [1/min]; ``None`` = the model's scenario speed, 0 = no gyroscopic terms
    n_modes : number of modes [-]; f_min : lowest frequency kept [Hz]

    Undamped (bearing, mesh and material damping left out; the gyroscopic terms kept, so the roots are
    λ = ±i ω): :func:`gearbox_mbs.frequency.modes.complex_modes` of (M, G, K). Returns ``f_hz`` (ascending),
    ``energy`` (kinetic-energy shares ``lateral`` (u_x, u_y, θ_x, θ_y) /
    ``axial`` (u_z) / ``torsional`` (spin) per mode) and ``n_dof``.
    """

    scale = 1.0 if speed_rpm is None else speed_rpm / model.scenario.speed_rpm
    lam, V = complex_modes(model.M, scale * model.G, model.K, n_modes, f_min_hz=f_min)
    return dict(f_hz=(lam.imag / (2 * math.pi)).tolist(), energy=energy_shares(model, V), n_dof=int(model.n))


def campbell(model, speeds_rpm, n_modes: int = 12) -> np.ndarray:
    """Natural frequencies [Hz] (len(speeds_rpm), n_modes) over drive speeds ``speeds_rpm`` [1/min] (NaN where
    fewer modes exist)."""
    out = np.full((len(speeds_rpm), n_modes), np.nan)
    for i, sp in enumerate(speeds_rpm):
        f = natural_frequencies(model, float(sp), n_modes)["f_hz"]
        out[i, :len(f)] = f
    return out


def energy_shares(model, V) -> list[dict]:
    """Kinetic-energy shares lateral / axial / torsional of the shaft coordinates per mode (columns of ``V``) [-]."""
    n = model.M.shape[0]
    loc = np.full(n, -1)
    for o in model.offsets.values():
        loc[o:o + NODE_DOF] = np.arange(NODE_DOF)
    groups = dict(lateral=np.isin(loc, (0, 1, 3, 4)), axial=loc == UZ, torsional=loc == PHI)
    M = model.M
    out = []
    for i in range(V.shape[1]):
        phi = V[:, i]
        tot = float(np.real(np.conj(phi) @ (M @ phi)))
        out.append({k: float(np.real(np.conj(np.where(m, phi, 0)) @ (M @ np.where(m, phi, 0)))) / tot
                    for k, m in groups.items()})
    return out
