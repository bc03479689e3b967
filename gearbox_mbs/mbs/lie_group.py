"""Lie-group rigid-body node coordinates (Exudyn ``NodeRigidBodyRotVecLG``) seen as Euler-parameter coordinates
(``NodeRigidBodyEP``), so that the force laws written on Euler parameters act on Lie-group nodes unchanged
(pure numpy, no Exudyn here).

A Lie-group node holds ``q = [u (3), ν − ν_ref (3)]`` (displacement, rotation vector relative to the reference
rotation vector ``ν_ref``; the rotation is R = exp(ν̃)) and ``q_t = [u̇, ω̄]`` with ω̄ the angular velocity in the
body frame; its rotational equations are taken in the body frame's tangent space: a variation is R → R exp(δΔ̃)
and the generalised force on δΔ is the body-frame torque. The same rotation in Euler parameters is p(ν), and

    δp = B(p) δΔ,   ṗ = B(p) ω̄,   B(p) = ½ [p]_L [0; I₃]   (4 × 3, [p]_L the left quaternion product),

so a law's Euler-parameter force Q_p maps to Q_Δ = Bᵀ Q_p (virtual work; Bᵀ removes the component along p, which
the Euler-parameter constraint takes) and its Jacobian to Tᵀ J T with T = diag(I₃, B) per node. The dependence
of B on the rotation is left out of the Jacobian (a modified-Newton matrix; the force is exact).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps

from gearbox_mbs.mbs.shaft import P_REF_Z


def rotation_vector(p) -> np.ndarray:
    """Rotation vector ν [rad] (3,) of unit Euler parameters ``p`` (4,) (|ν| ≤ π)."""
    p = np.asarray(p, float)
    p = p if p[0] >= 0 else -p
    s = np.linalg.norm(p[1:])
    if s < 1e-15:
        return 2.0 * p[1:]
    return 2.0 * np.arctan2(s, p[0]) * p[1:] / s


#: rotation vector of the shaft nodes' reference rotation (beam axis local x onto global z): (0, −π/2, 0)
NU_REF_Z = rotation_vector(P_REF_Z)


def euler_parameter_coordinates(q, q_t, nu_ref=NU_REF_Z, p_ref=P_REF_Z, continuous: bool = False):
    """Lie-group node coordinates ``q``, ``q_t`` (n, 6) → the ``NodeRigidBodyEP`` coordinates (n, 7) of the same
    states (Δp = p − ``p_ref``, ṗ = B ω̄) and B (n, 4, 3). ``continuous``: the rows are a time series whose Euler
    parameters are kept on one sign from sample to sample (as an Euler-parameter node integrates them)."""
    from gearbox_mbs.mbs.lie_group_kernel import to_euler_parameters

    q, q_t = np.ascontiguousarray(q, float), np.ascontiguousarray(q_t, float)
    n = len(q)
    q7, qt7, B = np.empty((n, 7)), np.empty((n, 7)), np.empty((n, 4, 3))
    to_euler_parameters(q.ravel(), q_t.ravel(), np.asarray(nu_ref, float), np.asarray(p_ref, float),
                        q7.ravel(), qt7.ravel(), B)
    if continuous and n > 1:
        p = q7[:, 3:] + np.asarray(p_ref, float)
        flip = (np.cumsum(np.r_[0, np.einsum("ij,ij->i", p[1:], p[:-1]) < 0]) % 2) == 1
        p[flip] *= -1.0
        qt7[flip, 3:] *= -1.0
        B[flip] *= -1.0
        q7[:, 3:] = p - np.asarray(p_ref, float)
    return q7, qt7, B


class LieGroupNodes:
    """A force law on Euler-parameter node coordinates (7 per node: ``law.force(t, q, q_t)``,
    ``law.jacobian(t, q, q_t, f_q, f_qt)``, dense or scipy-sparse) acting on Lie-group nodes (6 per node), all
    with the reference rotation vector ``nu_ref`` and reference Euler parameters ``p_ref``."""

    def __init__(self, law, n_nodes: int, nu_ref=NU_REF_Z, p_ref=P_REF_Z):
        self.law = law
        self.n = n = int(n_nodes)
        self.nu_ref = np.asarray(nu_ref, float)
        self.p_ref = np.asarray(p_ref, float)
        # the pattern of T = diag(I₃, B) per node (7n × 6n): the identity, then B row-major
        k = np.arange(n)[:, None]
        self._t_rows = np.concatenate([(7 * k + np.arange(3)).ravel(),
                                       (7 * k + 3 + np.repeat(np.arange(4), 3)[None, :]).ravel()])
        self._t_cols = np.concatenate([(6 * k + np.arange(3)).ravel(),
                                       (6 * k + 3 + np.tile(np.arange(3), 4)[None, :]).ravel()])

    def _ep(self, q, q_t):
        # the kernel called directly (not through euler_parameter_coordinates: its checks cost ≈ 5 µs a call, and
        # this runs on every force call of every Newton iteration)
        from gearbox_mbs.mbs.lie_group_kernel import to_euler_parameters

        q7, qt7, B = np.empty(7 * self.n), np.empty(7 * self.n), np.empty((self.n, 4, 3))
        to_euler_parameters(np.asarray(q, float), np.asarray(q_t, float), self.nu_ref, self.p_ref, q7, qt7, B)
        return q7, qt7, B

    def _transform(self, B):
        """T (7n × 6n, sparse) = diag(I₃, B) per node."""
        vals = np.concatenate([np.ones(3 * self.n), np.asarray(B).ravel()])
        return sps.csr_matrix((vals, (self._t_rows, self._t_cols)), shape=(7 * self.n, 6 * self.n))

    def force(self, t, q, q_t) -> np.ndarray:
        from gearbox_mbs.mbs.lie_group_kernel import to_body_frame

        q7, qt7, B = self._ep(q, q_t)
        out = np.empty(6 * self.n)
        to_body_frame(np.ascontiguousarray(self.law.force(t, q7, qt7), dtype=float), B, out)
        return out

    def jacobian(self, t, q, q_t, f_q=1.0, f_qt=0.0):
        q7, qt7, B = self._ep(q, q_t)
        J7 = self.law.jacobian(t, q7, qt7, f_q, f_qt)
        T = self._transform(B)
        if sps.issparse(J7):
            return (T.T @ J7.tocsr() @ T).tocsr()
        return np.asarray((T.T @ np.asarray(J7)) @ T)
