"""Compiled (numba) maps between Lie-group node coordinates and Euler-parameter coordinates
(:mod:`gearbox_mbs.mbs.lie_group`) — run on every force call of the nonlinear formulation's user laws, so their
per-call cost matters (numpy: ≈ 140 µs per call, a third of a step).

``cache=True``: compiled once per machine (≈ 1 s) into the per-user cache (:mod:`gearbox_mbs.cache`).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def to_euler_parameters(q, qt, nu_ref, p_ref, q7, qt7, B):
    """Nodes' Lie-group coordinates ``q``, ``qt`` (6 n,) → Euler-parameter coordinates ``q7``, ``qt7`` (7 n,)
    (Δp = p(ν_ref + q[3:6]) − ``p_ref``, ṗ = B ω̄) and the tangent maps ``B`` (n, 4, 3), B = ½ [p]_L [0; I₃]."""
    n = q.size // 6
    for i in range(n):
        o, e = 6 * i, 7 * i
        v0, v1, v2 = nu_ref[0] + q[o + 3], nu_ref[1] + q[o + 4], nu_ref[2] + q[o + 5]
        a = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        k = math.sin(0.5 * a) / a if a > 1e-4 else 0.5 - a * a / 48.0
        p0, p1, p2, p3 = math.cos(0.5 * a), k * v0, k * v1, k * v2
        b = B[i]
        b[0, 0], b[0, 1], b[0, 2] = -0.5 * p1, -0.5 * p2, -0.5 * p3
        b[1, 0], b[1, 1], b[1, 2] = 0.5 * p0, -0.5 * p3, 0.5 * p2
        b[2, 0], b[2, 1], b[2, 2] = 0.5 * p3, 0.5 * p0, -0.5 * p1
        b[3, 0], b[3, 1], b[3, 2] = -0.5 * p2, 0.5 * p1, 0.5 * p0
        w0, w1, w2 = qt[o + 3], qt[o + 4], qt[o + 5]
        for j in range(3):
            q7[e + j] = q[o + j]
            qt7[e + j] = qt[o + j]
        q7[e + 3], q7[e + 4], q7[e + 5], q7[e + 6] = p0 - p_ref[0], p1 - p_ref[1], p2 - p_ref[2], p3 - p_ref[3]
        for r in range(4):
            qt7[e + 3 + r] = b[r, 0] * w0 + b[r, 1] * w1 + b[r, 2] * w2


@njit(cache=True)
def to_body_frame(Q7, B, Q6):
    """Generalised forces on Euler-parameter coordinates ``Q7`` (7 n,) → on Lie-group coordinates ``Q6`` (6 n,):
    forces unchanged, Bᵀ Q_p on the body-frame rotation increments (the body-frame torque)."""
    n = Q6.size // 6
    for i in range(n):
        o, e = 6 * i, 7 * i
        for j in range(3):
            Q6[o + j] = Q7[e + j]
            Q6[o + 3 + j] = (B[i, 0, j] * Q7[e + 3] + B[i, 1, j] * Q7[e + 4] + B[i, 2, j] * Q7[e + 5]
                             + B[i, 3, j] * Q7[e + 6])
