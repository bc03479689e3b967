"""Single-node force laws on Euler-parameter nodes (pure numpy): speed drive, bearing tilt spring, axial torque.

Both use the spin/tilt map of :mod:`gearbox_mbs.contact.mesh_force` (rotation relative to the node reference,
global tilts θ_x, θ_y and spin φ) and return Exudyn's right-hand side and Jacobian of the left-hand side.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from gearbox_mbs.contact.mesh_force import _H_TX, _H_TY, _spin_hessian, node_map, reference_map, wrap_angle


def _rot_map(p_ref, L, q, q_t):
    a, vals, A = node_map(L, p_ref + q[3:7])      # A (3, 4): ∂(θx, θy, φ)/∂Δp
    return a, np.array(vals), A, A @ q_t[3:7]


def _hess(L, a):
    return [L.T @ h @ L for h in (_H_TX, _H_TY, _spin_hessian(a))]


@dataclass
class SpeedDrive:
    """Speed controller on one shaft node: torque T = −k_p (φ − θ_ref(t)) − k_d (φ̇ − Ω_ref(t)) about z.

    Parameters
    ----------
    p_ref : (4,) node reference Euler parameters [-]
    reference : callable ``t [s] -> (θ_ref [rad], Ω_ref [rad/s])``
    k_p : angle gain [N·m/rad]; k_d : speed gain [N·m·s/rad]
    """

    p_ref: np.ndarray
    reference: Callable[[float], tuple[float, float]]
    k_p: float
    k_d: float

    def __post_init__(self):
        self.L = reference_map(self.p_ref)

    def _torque(self, t, ang, rate) -> float:
        th, om = self.reference(t)
        return -self.k_p * wrap_angle(ang[2] - th) - self.k_d * (rate[2] - om)

    def torque(self, t, q, q_t) -> float:
        """Drive torque about +z [N·m] at time ``t`` [s] for node coordinates ``q``, ``q_t`` (7,)."""
        _, ang, _, rate = _rot_map(self.p_ref, self.L, q, q_t)
        return self._torque(t, ang, rate)

    def force(self, t, q, q_t):
        _, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        Q = np.zeros(7)
        Q[3:7] = A[2] * self._torque(t, ang, rate)
        return Q

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        a, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        T = self._torque(t, ang, rate)
        Hs = _hess(self.L, a)[2]
        J = np.zeros((7, 7))
        # Q = A_z T(q, q_t);  dT/dq = −k_p A_z − k_d (H q_t);  dT/dq_t = −k_d A_z
        dTdq = -self.k_p * A[2] - self.k_d * (Hs @ q_t[3:7])
        J[3:7, 3:7] = -(f_q * (np.outer(A[2], dTdq) + Hs * T) + f_qt * np.outer(A[2], -self.k_d * A[2]))
        return J


@dataclass
class TiltSpring:
    """Bearing tilt stiffness/damping about global x and y between a shaft node and ground [N·m/rad].

    Parameters
    ----------
    p_ref : (4,) node reference Euler parameters; k, c : tilt stiffness [N·m/rad] and damping [N·m·s/rad]
    """

    p_ref: np.ndarray
    k: float
    c: float

    def __post_init__(self):
        self.L = reference_map(self.p_ref)

    def force(self, t, q, q_t):
        a, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        M = -self.k * ang[:2] - self.c * rate[:2]
        Q = np.zeros(7)
        Q[3:7] = A[:2].T @ M
        return Q

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        a, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        M = -self.k * ang[:2] - self.c * rate[:2]
        H = _hess(self.L, a)
        Jq = np.zeros((4, 4))
        for r in range(2):
            dM = -self.k * A[r] - self.c * (H[r] @ q_t[3:7])
            Jq += np.outer(A[r], dM) + H[r] * M[r]
        Jqt = -self.c * A[:2].T @ A[:2]
        J = np.zeros((7, 7))
        J[3:7, 3:7] = -(f_q * Jq + f_qt * Jqt)
        return J


@dataclass
class AxialTorque:
    """A prescribed torque ``sign · T(t)`` about global +z on one node (e.g. the output load) [N·m]."""

    p_ref: np.ndarray
    torque: Callable[[float], float]
    sign: float = 1.0

    def __post_init__(self):
        self.L = reference_map(self.p_ref)

    def force(self, t, q, q_t):
        a, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        Q = np.zeros(7)
        Q[3:7] = A[2] * (self.sign * self.torque(t))
        return Q

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        a, ang, A, rate = _rot_map(self.p_ref, self.L, q, q_t)
        J = np.zeros((7, 7))
        J[3:7, 3:7] = -f_q * (self.L.T @ _spin_hessian(a) @ self.L) * (self.sign * self.torque(t))
        return J


class CombinedLaw:
    """Several node laws evaluated in one Exudyn ``ObjectGenericODE2`` (one Python call per evaluation).

    Parameters
    ----------
    parts : list of (law, node positions in the combined node list)
    n_nodes : number of nodes of the combined element
    """

    def __init__(self, parts, n_nodes: int):
        self.parts = [(law, np.concatenate([np.arange(7 * k, 7 * k + 7) for k in idx])) for law, idx in parts]
        self.n = 7 * n_nodes

    def force(self, t, q, q_t):
        Q = np.zeros(self.n)
        for law, ix in self.parts:
            Q[ix] += law.force(t, q[ix], q_t[ix])
        return Q

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        J = np.zeros((self.n, self.n))
        for law, ix in self.parts:
            J[np.ix_(ix, ix)] += law.jacobian(t, q[ix], q_t[ix], f_q, f_qt)
        return J
