"""Compiled (numba) force of :class:`gearbox_mbs.mbs.shaft.ShaftDamping` — one call per Newton iteration and
shaft in the nonlinear formulation, so its per-call cost matters (numpy: ≈ 100 µs for 100 nodes).

``cache=True``: compiled once per machine (≈ 1–2 s) into the per-user cache (:mod:`gearbox_mbs.cache`).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def shaft_damping_force(q, qt, p_ref, indptr, indices, data, out):
    """``out`` (7 n,) ← the generalised force of −D [v; ω] on ``NodeRigidBodyEP`` coordinates ``q``, ``qt``
    (7 n,): ω = G ṗ from the Euler parameters p = ``p_ref`` + q[3:7] of each node, D (6 n × 6 n) in CSR
    (``indptr``, ``indices``, ``data``), the torques returned as Gᵀ M."""
    n = q.size // 7
    vel = np.empty(6 * n)
    for i in range(n):
        o, v = 7 * i, 6 * i
        p0, p1, p2, p3 = p_ref[0] + q[o + 3], p_ref[1] + q[o + 4], p_ref[2] + q[o + 5], p_ref[3] + q[o + 6]
        d0, d1, d2, d3 = qt[o + 3], qt[o + 4], qt[o + 5], qt[o + 6]
        vel[v], vel[v + 1], vel[v + 2] = qt[o], qt[o + 1], qt[o + 2]
        vel[v + 3] = 2.0 * (-p1 * d0 + p0 * d1 - p3 * d2 + p2 * d3)
        vel[v + 4] = 2.0 * (-p2 * d0 + p3 * d1 + p0 * d2 - p1 * d3)
        vel[v + 5] = 2.0 * (-p3 * d0 - p2 * d1 + p1 * d2 + p0 * d3)
    f = np.empty(6 * n)
    for r in range(6 * n):
        s = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            s += data[k] * vel[indices[k]]
        f[r] = -s
    for i in range(n):
        o, v = 7 * i, 6 * i
        p0, p1, p2, p3 = p_ref[0] + q[o + 3], p_ref[1] + q[o + 4], p_ref[2] + q[o + 5], p_ref[3] + q[o + 6]
        mx, my, mz = f[v + 3], f[v + 4], f[v + 5]
        out[o], out[o + 1], out[o + 2] = f[v], f[v + 1], f[v + 2]
        out[o + 3] = 2.0 * (-p1 * mx - p2 * my - p3 * mz)
        out[o + 4] = 2.0 * (p0 * mx + p3 * my - p2 * mz)
        out[o + 5] = 2.0 * (-p3 * mx + p0 * my + p1 * mz)
        out[o + 6] = 2.0 * (p2 * mx - p1 * my + p0 * mz)
