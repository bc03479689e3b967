"""Lumped torsional gear pair with a speed-controlled pinion and a torque-loaded gear (no Exudyn).

The independent reference for the rigid limit of the Exudyn gearbox: when shafts and bearings are
very stiff, the multibody model reduces to two rotational inertias coupled by the helix halves of the
mesh. Each half h has the total stiffness K_h(φ1) = Σ_j k_j(φ1) of its slices (the *same* stiffness
function the multibody mesh element uses) and damping c_h = c_ratio K_h, acting on the normal
deflection δ = cos β_b (r_b1 e1 + r_b2 e2) while in contact (δ > 0; the back flank at δ < −2 b_n):

    J1 (ë1 + Ω̇_ref)       = −k_p e1 − k_d ė1 − r_b1 cos β_b Σ_h F_h
    J2 (ë2 + r21 Ω̇_ref)   = s_L T_load(t)   − r_b2 cos β_b Σ_h F_h

with e_i the spin deviations from the nominal angles (θ1n = θ_ref(t), θ2n = r21 θ_ref, r21 = −z1/z2),
the PD drive of the multibody model, and s_L = +1 (the load resists the gear's clockwise rotation).
Integrated with scipy's DOP853 (adaptive, error-controlled), i.e. by a different method than the
multibody model's implicit generalized-α.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp


@dataclass
class LumpedPair:
    """Parameters of the lumped pair.

    Parameters
    ----------
    J1, J2 : polar inertias of the pinion side and the gear side [kg·m²]
    rb1, rb2 : base radii [m]; beta_b : base helix angle [rad]; z1, z2 : teeth [-]
    half_stiffness : per half, callable ``phi1 [rad] -> total stiffness K_h [N/m]``
    c_ratio : per half, damping-to-stiffness ratio [s] (c_h = c_ratio K_h)
    half_backlash : b_n [m]
    k_p, k_d : drive gains [N·m/rad], [N·m·s/rad]
    reference : ``t -> (θ_ref [rad], Ω_ref [rad/s], Ω̇_ref [rad/s²])``
    load : ``t -> load torque magnitude [N·m]``
    """

    J1: float
    J2: float
    rb1: float
    rb2: float
    beta_b: float
    z1: int
    z2: int
    half_stiffness: Sequence[Callable[[float], float]]
    c_ratio: Sequence[float]
    half_backlash: float
    k_p: float
    k_d: float
    reference: Callable[[float], tuple[float, float, float]]
    load: Callable[[float], float]

    def mesh_forces(self, t, y) -> np.ndarray:
        """Normal force of every half [N] at state ``y = [e1, e2, ė1, ė2]``."""
        cb = np.cos(self.beta_b)
        th, om, _ = self.reference(t)
        phi1 = th + y[0]
        d = cb * (self.rb1 * y[0] + self.rb2 * y[1])
        dd = cb * (self.rb1 * y[2] + self.rb2 * y[3])
        # Scalar twin of gearbox_mbs.reduced.backlash.dead_zone(δ + b_n, b_n): the same law, its gap
        # −2 b_n ≤ δ ≤ 0 shifted so that δ = 0 is drive-flank contact at the nominal angles (tested equal). Inline:
        # it runs in every DOP853 right-hand side call on scalars, where numpy's 0-d np.where made the rhs 4×
        # slower (5.5 → 22 µs). Unlike the reduced models' mesh law, the damping acts only in contact, as in
        # the multibody mesh element this pair is the rigid-limit reference of.
        out = []
        for K, cr in zip(self.half_stiffness, self.c_ratio):
            k = K(phi1)
            if d > 0:
                out.append(k * d + cr * k * dd)
            elif d < -2 * self.half_backlash:
                out.append(k * (d + 2 * self.half_backlash) + cr * k * dd)
            else:
                out.append(0.0)
        return np.array(out)

    def rhs(self, t, y):
        cb = np.cos(self.beta_b)
        _, _, dom = self.reference(t)
        F = self.mesh_forces(t, y).sum()
        r21 = -self.z1 / self.z2
        a1 = (-self.k_p * y[0] - self.k_d * y[2] - self.rb1 * cb * F) / self.J1 - dom
        a2 = (self.load(t) - self.rb2 * cb * F) / self.J2 - r21 * dom
        return [y[2], y[3], a1, a2]

    def simulate(self, t_end: float, dt_out: float, rtol: float = 1e-9, max_step: float | None = None) -> dict:
        """Integrate from rest deviations (e = ė = 0) to ``t_end`` [s]; output every ``dt_out`` [s]; ``rtol``
        relative tolerance of DOP853 [-]; ``max_step`` largest step [s] (``None`` = ``dt_out``).

        Returns ``time`` [s], ``dte`` (transverse, r_b1 e1 + r_b2 e2) [m], ``force`` (N, n_halves) [N],
        ``e1``, ``e2`` [rad].
        """
        t = np.arange(int(round(t_end / dt_out)) + 1) * dt_out
        sol = solve_ivp(self.rhs, (0.0, t[-1]), [0.0, 0.0, 0.0, 0.0], method="DOP853", t_eval=t, rtol=rtol,
                        atol=1e-14, max_step=max_step or dt_out)
        if not sol.success:
            raise RuntimeError(f"lumped pair integration failed: {sol.message}")
        y = sol.y
        F = np.array([self.mesh_forces(tt, y[:, i]) for i, tt in enumerate(sol.t)])
        return dict(time=sol.t, dte=self.rb1 * y[0] + self.rb2 * y[1], force=F, e1=y[0], e2=y[1])
