"""Compiled (numba) kernel of the sliced half-mesh force law — the same arithmetic as
:meth:`gearbox_mbs.contact.mesh_force.SlicedHalfMesh.force` / ``jacobian`` (fast path), for speed inside Exudyn.

Tested against the numpy implementation (tests/contact/test_mesh_force.py, tests/mbs/test_linear_model.py).
``cache=True``: compiled once per machine into the ``numba/`` folder of the per-user cache
(:mod:`gearbox_mbs.cache`); :func:`announce_compile` says so before the first compilation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
#: wall time of the first compilation of this module's kernels [s] (measured on 2 cores at load 4: 35 s for
#: the linear formulation's, 25 s for the nonlinear one's; the nonlinear one took ≈ 105 s on a busier machine)
COMPILE_S = (30, 100)
_announced = []


def announce_compile(kernels: tuple) -> None:
    """One line on stderr when the ``kernels`` (numba dispatchers of this module) are not in numba's disk
    cache yet (first use on a machine): their next call compiles them, once."""
    import glob
    import os
    import sys

    if _announced:
        return
    _announced.append(True)
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if folder and all(glob.glob(os.path.join(folder, "**", f"mesh_kernel.{k.py_func.__name__}-"
                                                          f"{k.py_func.__code__.co_firstlineno}.*.nbi"), recursive=True)
                      for k in kernels):
        return
    print(f"gearbox_mbs: compiling the mesh-force kernels (numba, once per machine, ≈ {COMPILE_S[0]}–"
          f"{COMPILE_S[1]} s; cached in {folder or 'the package folder'})", file=sys.stderr, flush=True)


@njit(cache=True)
def _node(L, p):
    a = L @ p
    a0, a1, a2, a3 = a[0], a[1], a[2], a[3]
    rho = a0 * a0 + a3 * a3
    tx = 2.0 * (a0 * a1 - a2 * a3)
    ty = 2.0 * (a1 * a3 + a0 * a2)
    phi = 2.0 * math.atan2(a3, a0)
    grad = np.empty((3, 4))
    grad[0, 0] = 2 * a1
    grad[0, 1] = 2 * a0
    grad[0, 2] = -2 * a3
    grad[0, 3] = -2 * a2
    grad[1, 0] = 2 * a2
    grad[1, 1] = 2 * a3
    grad[1, 2] = 2 * a0
    grad[1, 3] = 2 * a1
    grad[2, 0] = -2 * a3 / rho
    grad[2, 1] = 0.0
    grad[2, 2] = 0.0
    grad[2, 3] = 2 * a0 / rho
    G = grad @ L
    h = np.zeros((4, 4))
    h[0, 0] = 4 * a0 * a3 / (rho * rho)
    h[3, 3] = -h[0, 0]
    h[0, 3] = 2 * (a3 * a3 - a0 * a0) / (rho * rho)
    h[3, 0] = h[0, 3]
    Hs = L.T @ h @ L
    return tx, ty, phi, G, Hs


@njit(cache=True)
def _lookup(tab, slope, cpr, phi1):
    N = slope.shape[0]
    x = (phi1 * cpr) % 1.0 * N
    i = int(x)
    if i >= N:
        i = N - 1
    f = x - i
    return tab[i] + f * (slope[i] / N), slope[i] * cpr


@njit(cache=True)
def _contact_small(w, wt, phi1, om1, om2, B0, Bb, ktab, kslope, kcpr, has_fric, ftab, fslope, mu, bf, bh, bt,
                   ptab, pslope, dB, hb, cr, g, dg1, dg2, gb, dgb1, dgb2, want_jac, assume_contact=False):
    """Q_w (12,) and, if ``want_jac``, ∂Q_w/∂w, ∂Q_w/∂w_t (12, 12) of one half-mesh in small-motion coordinates.

    Drive-flank rows B0 + s̄_j dB with the contact positions s̄_j(φ1) from ``ptab``/``pslope`` (zeros: the
    pitch point). ``assume_contact`` (0 off, 1, 2): the Jacobian treats every slice as in contact on the flank
    that carries the load — with none yet, the drive flanks (1) or the back flanks (2: coast) — a Newton
    iteration matrix that stays good while the load builds up (the force is exact either way)."""
    k, dk = _lookup(ktab, kslope, kcpr, phi1)
    sb, dsb = _lookup(ptab, pslope, kcpr, phi1)
    S = B0.shape[0]
    B = B0 + sb.reshape(S, 1) * dB.reshape(1, 12)
    dBw = dB @ w
    dBwt = dB @ wt
    d = B @ w - g
    db = Bb @ w + gb + 2.0 * hb
    d_t = B @ wt - dg1 * om1 - dg2 * om2
    db_t = Bb @ wt + dgb1 * om1 + dgb2 * om2
    ind = np.zeros(S)
    inb = np.zeros(S)
    for j in range(S):
        if d[j] > 0.0 and d[j] + cr * d_t[j] > 0.0:         # in contact and pressing (a slice never pulls)
            ind[j] = 1.0
        if db[j] < 0.0 and db[j] + cr * db_t[j] < 0.0:
            inb[j] = 1.0
    kd = k * ind
    kb = k * inb
    Fd = kd * (d + cr * d_t)
    Fb = kb * (db + cr * db_t)
    Qw = -(Fd @ B + Fb @ Bb)
    f = np.zeros(S)
    h = np.zeros(S)
    fz = np.zeros(S)
    df = np.zeros(S)
    dh = np.zeros(S)
    dfz = np.zeros(S)
    if has_fric:
        fv, fs = _lookup(ftab, fslope, kcpr, phi1)
        f = fv[:S] * ind
        h = fv[S:2 * S] * ind
        fz = fv[2 * S:3 * S] * ind
        df = fs[:S] * ind
        dh = fs[S:2 * S] * ind
        dfz = fs[2 * S:3 * S] * ind
        Qw += mu * ((Fd @ f) * bf + (Fd @ h) * bh + (Fd @ fz) * bt)
    dQ = np.zeros((12, 12))
    dQt = np.zeros((12, 12))
    if not want_jac:
        return Qw, dQ, dQt
    if assume_contact:
        # the flank that carries the load (the back flanks in coast), with no load yet the scenario's
        # (assume_contact 2: coast); every other slice assumed in contact there
        if -np.sum(Fb) > np.sum(Fd) or (assume_contact == 2 and -np.sum(Fb) >= np.sum(Fd)):
            for j in range(S):
                inb[j] = 1.0 - ind[j]
            kb = k * inb
            Fb = kb * (db + cr * db_t)
        else:
            for j in range(S):
                ind[j] = 1.0 - inb[j]
            kd = k * ind
            Fd = kd * (d + cr * d_t)
    dFd = kd.reshape(S, 1) * B
    dFb = kb.reshape(S, 1) * Bb
    dFd_t = (cr * kd).reshape(S, 1) * B
    dFb_t = (cr * kb).reshape(S, 1) * Bb
    for j in range(S):
        dFd[j, 5] += -kd[j] * dg1[j] + dk[j] * ind[j] * (d[j] + cr * d_t[j]) + kd[j] * dsb[j] * (dBw + cr * dBwt)
        dFd[j, 11] += -kd[j] * dg2[j]
        dFb[j, 5] += kb[j] * dgb1[j] + dk[j] * inb[j] * (db[j] + cr * db_t[j])
        dFb[j, 11] += kb[j] * dgb2[j]
        dFd_t[j, 5] += -cr * kd[j] * dg1[j]
        dFd_t[j, 11] += -cr * kd[j] * dg2[j]
        dFb_t[j, 5] += cr * kb[j] * dgb1[j]
        dFb_t[j, 11] += cr * kb[j] * dgb2[j]
    dQ = -(B.T @ dFd + Bb.T @ dFb)
    dQ[:, 5] -= (Fd @ dsb) * dB
    dQt = -(B.T @ dFd_t + Bb.T @ dFb_t)
    if has_fric:
        rowF = f @ dFd
        rowH = h @ dFd
        rowT = fz @ dFd
        rowF[5] += Fd @ df
        rowH[5] += Fd @ dh
        rowT[5] += Fd @ dfz
        dQ += mu * (np.outer(bf, rowF) + np.outer(bh, rowH) + np.outer(bt, rowT))
        dQt += mu * (np.outer(bf, f @ dFd_t) + np.outer(bh, h @ dFd_t) + np.outer(bt, fz @ dFd_t))
    return Qw, dQ, dQt


@njit(cache=True)
def mesh_eval_small(w, wt, pn1, pn2, on1, on2, B, Bb, ktab, kslope, kcpr, has_fric, ftab, fslope, mu, bf, bh, bt,
                    ptab, pslope, dB, hb, cr, g, dg1, dg2, gb, dgb1, dgb2, want_jac, fq, fqt, assume_contact):
    """Q_w (12,) and, if ``want_jac``, ``fq ∂(−Q_w)/∂w + fqt ∂(−Q_w)/∂w_t`` (12, 12) of one half-mesh whose
    coordinates are the small-motion vectors ``w``, ``wt`` (12,) (spin entries: deviations from the nominal
    angles ``pn1``, ``pn2`` [rad] at the nominal rates ``on1``, ``on2`` [rad/s])."""
    Qw, dQ, dQt = _contact_small(w, wt, pn1 + w[5], on1 + wt[5], on2 + wt[11], B, Bb, ktab, kslope, kcpr, has_fric,
                                 ftab, fslope, mu, bf, bh, bt, ptab, pslope, dB, hb, cr, g, dg1, dg2, gb, dgb1, dgb2,
                                 want_jac, assume_contact)
    return Qw, -(fq * dQ + fqt * dQt)


@njit(cache=True)
def mesh_eval(q, qt, pn1, pn2, on1, on2, L1, L2, pref1, pref2, HX1, HY1, HX2, HY2, B, Bb,
              ktab, kslope, kcpr, has_fric, ftab, fslope, mu, bf, bh, bt, ptab, pslope, dB, hb, cr,
              g, dg1, dg2, gb, dgb1, dgb2, want_jac, fq, fqt, assume_contact):
    """Force (14,) and, if ``want_jac``, ``fq ∂(−Q)/∂q + fqt ∂(−Q)/∂q_t`` (14, 14) of one half-mesh on the
    Euler-parameter node coordinates ``q``, ``qt`` (14,) (``assume_contact``: see :func:`_contact_small`)."""
    tx1, ty1, ph1, G1, Hs1 = _node(L1, pref1 + q[3:7])
    tx2, ty2, ph2, G2, Hs2 = _node(L2, pref2 + q[10:14])
    e1 = (ph1 - pn1 + math.pi) % TWO_PI - math.pi
    e2 = (ph2 - pn2 + math.pi) % TWO_PI - math.pi
    w = np.empty(12)
    w[0] = q[0]; w[1] = q[1]; w[2] = q[2]; w[3] = tx1; w[4] = ty1; w[5] = e1
    w[6] = q[7]; w[7] = q[8]; w[8] = q[9]; w[9] = tx2; w[10] = ty2; w[11] = e2
    r1 = G1 @ qt[3:7]
    r2 = G2 @ qt[10:14]
    wt = np.empty(12)
    wt[0] = qt[0]; wt[1] = qt[1]; wt[2] = qt[2]; wt[3] = r1[0]; wt[4] = r1[1]; wt[5] = r1[2]
    wt[6] = qt[7]; wt[7] = qt[8]; wt[8] = qt[9]; wt[9] = r2[0]; wt[10] = r2[1]; wt[11] = r2[2]
    Qw, dQ, dQt = _contact_small(w, wt, pn1 + e1, on1 + r1[2], on2 + r2[2], B, Bb, ktab, kslope, kcpr, has_fric,
                                 ftab, fslope, mu, bf, bh, bt, ptab, pslope, dB, hb, cr, g, dg1, dg2, gb, dgb1, dgb2,
                                 want_jac, assume_contact)
    Q = np.empty(14)
    Q[0:3] = Qw[0:3]
    Q[3:7] = Qw[3:6] @ G1
    Q[7:10] = Qw[6:9]
    Q[10:14] = Qw[9:12] @ G2
    J = np.zeros((14, 14))
    if not want_jac:
        return Q, J
    A = np.zeros((12, 14))
    A[0, 0] = 1.0; A[1, 1] = 1.0; A[2, 2] = 1.0; A[6, 7] = 1.0; A[7, 8] = 1.0; A[8, 9] = 1.0
    A[3:6, 3:7] = G1
    A[9:12, 10:14] = G2
    Jq = A.T @ dQ @ A
    Jq[3:7, 3:7] += Qw[3] * HX1 + Qw[4] * HY1 + Qw[5] * Hs1
    Jq[10:14, 10:14] += Qw[9] * HX2 + Qw[10] * HY2 + Qw[11] * Hs2
    W = np.zeros((12, 14))
    W[3, 3:7] = HX1 @ qt[3:7]
    W[4, 3:7] = HY1 @ qt[3:7]
    W[5, 3:7] = Hs1 @ qt[3:7]
    W[9, 10:14] = HX2 @ qt[10:14]
    W[10, 10:14] = HY2 @ qt[10:14]
    W[11, 10:14] = Hs2 @ qt[10:14]
    AtD = A.T @ dQt
    Jq += AtD @ W
    J = -(fq * Jq + fqt * (AtD @ A))
    return Q, J


@njit(cache=True)
def half_meshes_small(q, qt, idx, pn, on, B, Bb, ktab, kslope, kn, kcpr, has_fric, ftab, fslope, fn, mu, bf, bh,
                      bt, ptab, pslope, dB, hb, cr, gaps, coef_gap, gap_coef, want_jac, fq, fqt, assume_contact, f_out,
                      jac_out):
    """All half-meshes of a model in small-motion coordinates in one call.

    ``q``, ``qt`` (n,) the integrated coordinates; per half-mesh h: ``idx[h]`` (12,) its coordinates in ``q``,
    ``pn[h]``, ``on[h]`` (2,) nominal angles [rad] and rates [rad/s], rows ``B[h]``, ``Bb[h]`` (S, 12)
    (padded slices have zero rows and zero stiffness), stiffness tables ``ktab[h]``/``kslope[h]`` of
    ``kn[h]`` rows, cycles per rad ``kcpr[h]``, friction tables likewise (f, h, f ζ weights: 3 S columns), friction
    force, axial-moment and tilting-moment vectors ``bf[h]``, ``bh[h]``, ``bt[h]`` (12,), ``gaps[h]`` (6, S) — or,
    where ``coef_gap[h]``, the gaps from the harmonics of the actual spin angles ``gap_coef[h]`` (2, 5, S)
    (:func:`gearbox_mbs.geometry.deviations.mounting_gap_coefficients`). Adds Q_w to ``f_out`` (n,) and, with
    ``want_jac``, writes ``fq ∂(−Q_w)/∂w + fqt ∂(−Q_w)/∂w_t`` to ``jac_out[h]``.
    """
    H = idx.shape[0]
    w = np.empty(12)
    wt = np.empty(12)
    gh = np.empty((6, gaps.shape[2]))
    for h in range(H):
        for r in range(12):
            w[r] = q[idx[h, r]]
            wt[r] = qt[idx[h, r]]
        nk = kn[h]
        kt = ktab[h, :nk + 1]
        ks = kslope[h, :nk]
        nf = fn[h]
        ft = ftab[h, :nf + 1]
        fs = fslope[h, :nf]
        if coef_gap[h]:
            a1 = pn[h, 0] + w[5]
            a2 = pn[h, 1] + w[11]
            c1, s1, c2, s2 = np.cos(a1), np.sin(a1), np.cos(a2), np.sin(a2)
            for fl in range(2):
                gc = gap_coef[h, fl]
                gh[3 * fl] = gc[0] + c1 * gc[1] + s1 * gc[2] + c2 * gc[3] + s2 * gc[4]
                gh[3 * fl + 1] = c1 * gc[2] - s1 * gc[1]
                gh[3 * fl + 2] = c2 * gc[4] - s2 * gc[3]
            g = gh
        else:
            g = gaps[h]
        Qw, dQ, dQt = _contact_small(w, wt, pn[h, 0] + w[5], on[h, 0] + wt[5], on[h, 1] + wt[11], B[h], Bb[h],
                                     kt, ks, kcpr[h], has_fric[h], ft, fs, mu[h], bf[h], bh[h], bt[h],
                                     ptab[h, :nk + 1], pslope[h, :nk], dB[h], hb[h], cr[h],
                                     g[0], g[1], g[2], g[3], g[4], g[5], want_jac, assume_contact)
        for r in range(12):
            f_out[idx[h, r]] += Qw[r]
        if want_jac:
            jac_out[h] = -(fq * dQ + fqt * dQt)


@njit(cache=True)
def slice_history(W, Wt, pn, on, B0, Bb, ktab, kslope, kcpr, hb, cr, gaps, ptab, pslope, dB):
    """Slice forces over time for post-processing: ``W``, ``Wt`` (N, 12) small-motion coordinates, ``pn``,
    ``on`` (N, 2) nominal angles [rad] and rates [rad/s], ``gaps`` (N, 6, S) or (1, 6, S) (constant). Returns
    the slice forces F (N, S) [N] (drive flank > 0, back flank < 0) and the drive / back contact masks; drive-flank
    rows B0 + s̄ dB with the contact positions of ``ptab``/``pslope``."""
    N = W.shape[0]
    S = B0.shape[0]
    F = np.zeros((N, S))
    drive = np.zeros((N, S), np.bool_)
    back = np.zeros((N, S), np.bool_)
    for m in range(N):
        w = W[m]
        wt = Wt[m]
        g = gaps[m if gaps.shape[0] > 1 else 0]
        om1 = on[m, 0] + wt[5]
        om2 = on[m, 1] + wt[11]
        k, dk = _lookup(ktab, kslope, kcpr, pn[m, 0] + w[5])
        sb, dsb = _lookup(ptab, pslope, kcpr, pn[m, 0] + w[5])
        B = B0 + sb.reshape(S, 1) * dB.reshape(1, 12)
        d = B @ w - g[0]
        db = Bb @ w + g[3] + 2.0 * hb
        d_t = B @ wt - g[1] * om1 - g[2] * om2
        db_t = Bb @ wt + g[4] * om1 + g[5] * om2
        for j in range(S):
            if d[j] > 0.0 and d[j] + cr * d_t[j] > 0.0:         # a slice never pulls
                F[m, j] += k[j] * (d[j] + cr * d_t[j])
                drive[m, j] = True
            if db[j] < 0.0 and db[j] + cr * db_t[j] < 0.0:
                F[m, j] += k[j] * (db[j] + cr * db_t[j])
                back[m, j] = True
    return F, drive, back
