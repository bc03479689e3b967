"""Fixed-step RK4 engine for the star train: numba (parallel over cells) and a numpy fallback, same numbers.

The step is tied to the forcing period, ``h = 2π / (ω · n_steps)``, so the mesh phase at step ``n`` and RK
sub-step ``s`` (0: start, 1: middle, 2: end) is ``θ = 2π (n + s/2) / n_steps`` whatever the speed: the stiffness
shape and TE tables (:class:`Tables`) are computed once and shared by every cell. Per-cell values that vary
(ω, torque, ζ, b, ε, E) come as arrays of shape ``(n_cells, 1)`` (constant) or ``(n_cells, n_periods)`` (one
value per mesh cycle: random excitation). Only once-per-period samples (the Poincaré section at θ = 0) of
the last ``n_keep`` periods are returned. Numba kernels: a three-planet kernel integrating blocks of 8 cells
together (column-major block state, ~35 % less CPU per step than the per-cell loop) and a general per-cell
kernel for any planet number (``kernel="scalar"``). All backends perform the same floating-point operations in the
same order, so they agree to the last bit on the same machine (tested).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

try:  # numba is a declared dependency, but keep the fallback usable without it
    from numba import njit, prange
    HAVE_NUMBA = True
    NUMBA_UNAVAILABLE = ""
except Exception as _err:  # pragma: no cover
    HAVE_NUMBA = False
    NUMBA_UNAVAILABLE = f"import numba failed: {type(_err).__name__}: {_err}"   # why, for the fallback warning

from gearbox_mbs.errors import check_choice, check_int
from gearbox_mbs.reduced.backlash import dead_zone
from gearbox_mbs.reduced.planetary import stiffness_shape

__all__ = ["Tables", "make_tables", "CellBatch", "integrate_cells", "integrate_dense", "HAVE_NUMBA"]


@dataclass(frozen=True)
class Tables:
    """Per-step tables of one forcing period (all dimensionless).

    Attributes
    ----------
    ks : stiffness shape κ̃ (k = k_m(1 + ε κ̃)), shape (n_steps, 3, 2N)
    es, ec : sin and cos of the TE phase θ + φ_e, shape (n_steps, 3, 2N)
    n_steps : RK4 steps per forcing period
    """

    ks: np.ndarray
    es: np.ndarray
    ec: np.ndarray
    n_steps: int


def make_tables(model, n_steps: int = 64) -> Tables:
    """Tabulate the stiffness shape and TE phase functions at every RK4 (sub)step of one period.

    Parameters
    ----------
    model : :class:`~gearbox_mbs.reduced.planetary.ReducedStarModel`
    n_steps : steps per forcing period [-]
    """
    n_steps = check_int("n_steps", n_steps, 4, 100000)
    th = 2.0 * math.pi * (np.arange(n_steps)[:, None] + 0.5 * np.arange(3)[None, :]) / n_steps
    th = th[:, :, None]
    ks = np.ascontiguousarray(stiffness_shape(model, th))
    es = np.ascontiguousarray(np.sin(th + model.phase_e))
    ec = np.ascontiguousarray(np.cos(th + model.phase_e))
    return Tables(ks=ks, es=es, ec=ec, n_steps=n_steps)


@dataclass
class CellBatch:
    """Per-cell inputs of a batch (dimensionless unless stated).

    Attributes
    ----------
    y0 : initial states [u, u'], shape (n_cells, 2(N+1))
    omega : mesh frequency ω/ω_n, shape (n_cells, 1 or n_periods)
    torque : sun torque [N m], shape (n_cells, 1 or n_periods)
    zeta : damping ratio, shape (n_cells, 1 or n_periods)
    b : backlash b0/L, shape (n_cells, 1 or n_periods)
    eps : stiffness fluctuation, shape (n_cells,)
    te : TE amplitude E/L, shape (n_cells,)
    """

    y0: np.ndarray
    omega: np.ndarray
    torque: np.ndarray
    zeta: np.ndarray
    b: np.ndarray
    eps: np.ndarray
    te: np.ndarray

    @property
    def n_cells(self) -> int:
        return self.y0.shape[0]


def _as2(a, n):
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 0:
        a = np.full((n, 1), float(a))
    elif a.ndim == 1:
        a = a[:, None]
    return np.ascontiguousarray(a)


def make_batch(y0, omega, torque, zeta, b, eps, te) -> CellBatch:
    """Build a :class:`CellBatch`, broadcasting scalars/1-D arrays to the documented shapes."""
    y0 = np.ascontiguousarray(np.atleast_2d(np.asarray(y0, dtype=np.float64)))
    n = y0.shape[0]
    e1 = np.ascontiguousarray(np.broadcast_to(np.asarray(eps, np.float64), (n,)))
    t1 = np.ascontiguousarray(np.broadcast_to(np.asarray(te, np.float64), (n,)))
    return CellBatch(y0, _as2(omega, n), _as2(torque, n), _as2(zeta, n), _as2(b, n), e1, t1)


# ---------------------------------------------------------------------------------------------- numba
if HAVE_NUMBA:
    @njit(cache=True, inline="always")
    def _gap(x, hb):
        # nopython copy of gearbox_mbs.reduced.backlash.dead_zone (half backlash hb); same result bit for bit
        if x > hb:
            return x - hb
        if x < -hb:
            return x + hb
        return 0.0

    @njit(cache=True, inline="always")
    def _rhs(y, dy, n, s, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr):
        ted = te * w
        sfs = 0.0
        sfr = 0.0
        for i in range(npl):
            xs = y[i] - te * es[n, s, i]
            vs = y[nq + i] - ted * ec[n, s, i]
            Fs = (1.0 + eps * ks[n, s, i]) * _gap(xs, hb) + (zt * c_u[i]) * vs
            j = npl + i
            xr = (y[npl] - y[i]) - te * es[n, s, j]
            vr = (y[nq + npl] - y[nq + i]) - ted * ec[n, s, j]
            Fr = (1.0 + eps * ks[n, s, j]) * _gap(xr, hb) + (zt * c_u[j]) * vr
            fs[i] = Fs
            fr[i] = Fr
            sfs = sfs + Fs
            sfr = sfr + Fr
        for i in range(nq):
            dy[i] = y[nq + i]
        for i in range(npl):
            dy[nq + i] = tq * f_u[i] - (a_s * sfs + a_p[i] * (fs[i] - fr[i]))
        dy[nq + npl] = tq * f_u[npl] - (a_s * sfs + a_r * sfr)

    @njit(cache=True, inline="always")
    def _step(y, n, h, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr,
              k1, k2, k3, k4, yt):
        """One RK4 step (table row n) of one cell in place."""
        m = 2 * nq
        hh = 0.5 * h
        h6 = h / 6.0
        _rhs(y, k1, n, 0, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr)
        for j in range(m):
            yt[j] = y[j] + hh * k1[j]
        _rhs(yt, k2, n, 1, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr)
        for j in range(m):
            yt[j] = y[j] + hh * k2[j]
        _rhs(yt, k3, n, 1, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr)
        for j in range(m):
            yt[j] = y[j] + h * k3[j]
        _rhs(yt, k4, n, 2, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr)
        for j in range(m):
            y[j] = y[j] + h6 * (((k1[j] + 2.0 * k2[j]) + 2.0 * k3[j]) + k4[j])

    @njit(cache=True)
    def _period(y, nst, ks, es, ec, eps, te, w, zt, hb, tq, a_s, a_p, a_r, c_u, f_u,
                k1, k2, k3, k4, yt, fs, fr):
        """Advance one cell by one forcing period in place."""
        nq = f_u.shape[0]
        npl = nq - 1
        h = 2.0 * math.pi / (w * nst)
        for n in range(nst):
            _step(y, n, h, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr,
                  k1, k2, k3, k4, yt)

    @njit(cache=True, parallel=True)
    def _cells_numba(y0, omega, torque, zeta, bb, eps, te, ks, es, ec, a_s, a_p, a_r, c_u, f_u,
                     n_periods, n_keep, d0, n_trans_lyap, out, lyap):
        nc, m = y0.shape
        nst = ks.shape[0]
        npl = f_u.shape[0] - 1
        for c in prange(nc):
            y = y0[c].copy()
            z = y0[c].copy()
            for j in range(m):  # shadow trajectory for the Lyapunov exponent, offset along (1,…,1)/sqrt(m)
                z[j] = y[j] + d0 / math.sqrt(m)
            k1 = np.empty(m)
            k2 = np.empty(m)
            k3 = np.empty(m)
            k4 = np.empty(m)
            yt = np.empty(m)
            fs = np.empty(npl)
            fr = np.empty(npl)
            acc = 0.0
            cnt = 0
            for k in range(n_periods):
                iw = k if omega.shape[1] > 1 else 0
                it = k if torque.shape[1] > 1 else 0
                iz = k if zeta.shape[1] > 1 else 0
                ib = k if bb.shape[1] > 1 else 0
                w = omega[c, iw]
                _period(y, nst, ks, es, ec, eps[c], te[c], w, zeta[c, iz], 0.5 * bb[c, ib], torque[c, it],
                        a_s, a_p, a_r, c_u, f_u, k1, k2, k3, k4, yt, fs, fr)
                if d0 > 0.0:
                    _period(z, nst, ks, es, ec, eps[c], te[c], w, zeta[c, iz], 0.5 * bb[c, ib], torque[c, it],
                            a_s, a_p, a_r, c_u, f_u, k1, k2, k3, k4, yt, fs, fr)
                    d = 0.0
                    for j in range(m):
                        d += (z[j] - y[j]) ** 2
                    d = math.sqrt(d)
                    if d == 0.0:
                        d = d0 * 1e-300
                    if k >= n_trans_lyap:
                        acc += math.log(d / d0)
                        cnt += 1
                    for j in range(m):
                        z[j] = y[j] + (z[j] - y[j]) * (d0 / d)
                kk = k - (n_periods - n_keep)
                if kk >= 0:
                    for j in range(m):
                        out[c, kk, j] = y[j]
            lyap[c] = acc / cnt if cnt > 0 else np.nan


    BLOCK = 8  # cells per SIMD block of the three-planet kernel

    @njit(cache=True, inline="always")
    def _rhs3(Y, D, kn, en, cn, P, a_s, ap0, ap1, ap2, a_r, c0, c1, c2, c3, c4, c5, f0, f1, f2, f3):
        """Three-planet right-hand side for a block of cells (columns); same operations as :func:`_rhs`.

        ``max(x − hb, 0) + min(x + hb, 0)`` is the branch-free form of the dead zone :func:`_gap` (twin of
        :func:`gearbox_mbs.reduced.backlash.dead_zone`), exactly equal for hb ≥ 0; inlined for SIMD."""
        for c in range(BLOCK):
            eps = P[0 * BLOCK + c]
            te = P[1 * BLOCK + c]
            ted = P[2 * BLOCK + c]
            zt = P[3 * BLOCK + c]
            hb = P[4 * BLOCK + c]
            tq = P[5 * BLOCK + c]
            u0 = Y[0 * BLOCK + c]
            u1 = Y[1 * BLOCK + c]
            u2 = Y[2 * BLOCK + c]
            u3 = Y[3 * BLOCK + c]
            v0 = Y[4 * BLOCK + c]
            v1 = Y[5 * BLOCK + c]
            v2 = Y[6 * BLOCK + c]
            v3 = Y[7 * BLOCK + c]
            x = u0 - te * en[0]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fs0 = (1.0 + eps * kn[0]) * g + (zt * c0) * (v0 - ted * cn[0])
            x = u1 - te * en[1]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fs1 = (1.0 + eps * kn[1]) * g + (zt * c1) * (v1 - ted * cn[1])
            x = u2 - te * en[2]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fs2 = (1.0 + eps * kn[2]) * g + (zt * c2) * (v2 - ted * cn[2])
            x = (u3 - u0) - te * en[3]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fr0 = (1.0 + eps * kn[3]) * g + (zt * c3) * ((v3 - v0) - ted * cn[3])
            x = (u3 - u1) - te * en[4]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fr1 = (1.0 + eps * kn[4]) * g + (zt * c4) * ((v3 - v1) - ted * cn[4])
            x = (u3 - u2) - te * en[5]
            g = max(x - hb, 0.0) + min(x + hb, 0.0)
            Fr2 = (1.0 + eps * kn[5]) * g + (zt * c5) * ((v3 - v2) - ted * cn[5])
            sfs = (Fs0 + Fs1) + Fs2
            sfr = (Fr0 + Fr1) + Fr2
            D[0 * BLOCK + c] = v0
            D[1 * BLOCK + c] = v1
            D[2 * BLOCK + c] = v2
            D[3 * BLOCK + c] = v3
            D[4 * BLOCK + c] = tq * f0 - (a_s * sfs + ap0 * (Fs0 - Fr0))
            D[5 * BLOCK + c] = tq * f1 - (a_s * sfs + ap1 * (Fs1 - Fr1))
            D[6 * BLOCK + c] = tq * f2 - (a_s * sfs + ap2 * (Fs2 - Fr2))
            D[7 * BLOCK + c] = tq * f3 - (a_s * sfs + a_r * sfr)

    @njit(cache=True, inline="always")
    def _axpy(YT, Y, K, P, row):
        for j in range(8):
            for c in range(BLOCK):
                YT[j * BLOCK + c] = Y[j * BLOCK + c] + P[row * BLOCK + c] * K[j * BLOCK + c]

    @njit(cache=True)
    def _period3(Y, ks, es, ec, P, a_s, a_p, a_r, c_u, f_u, K1, K2, K3, K4, YT):
        ap0, ap1, ap2 = a_p[0], a_p[1], a_p[2]
        c0, c1, c2, c3, c4, c5 = c_u[0], c_u[1], c_u[2], c_u[3], c_u[4], c_u[5]
        f0, f1, f2, f3 = f_u[0], f_u[1], f_u[2], f_u[3]
        for n in range(ks.shape[0]):
            _rhs3(Y, K1, ks[n, 0], es[n, 0], ec[n, 0], P, a_s, ap0, ap1, ap2, a_r, c0, c1, c2, c3, c4, c5, f0, f1, f2, f3)
            _axpy(YT, Y, K1, P, 7)
            _rhs3(YT, K2, ks[n, 1], es[n, 1], ec[n, 1], P, a_s, ap0, ap1, ap2, a_r, c0, c1, c2, c3, c4, c5, f0, f1, f2, f3)
            _axpy(YT, Y, K2, P, 7)
            _rhs3(YT, K3, ks[n, 1], es[n, 1], ec[n, 1], P, a_s, ap0, ap1, ap2, a_r, c0, c1, c2, c3, c4, c5, f0, f1, f2, f3)
            _axpy(YT, Y, K3, P, 6)
            _rhs3(YT, K4, ks[n, 2], es[n, 2], ec[n, 2], P, a_s, ap0, ap1, ap2, a_r, c0, c1, c2, c3, c4, c5, f0, f1, f2, f3)
            for j in range(8):
                for c in range(BLOCK):
                    Y[j * BLOCK + c] = Y[j * BLOCK + c] + P[8 * BLOCK + c] * (((K1[j * BLOCK + c] + 2.0 * K2[j * BLOCK + c]) + 2.0 * K3[j * BLOCK + c]) + K4[j * BLOCK + c])

    @njit(cache=True, parallel=True)
    def _cells3_numba(y0, omega, torque, zeta, bb, eps, te, ks, es, ec, a_s, a_p, a_r, c_u, f_u,
                      n_periods, n_keep, d0, n_trans_lyap, out, lyap):
        nc, m = y0.shape
        nst = ks.shape[0]
        B = BLOCK
        for ib in prange(nc // B):
            c0 = ib * B
            Y = np.empty(m * B)
            Z = np.empty(m * B)
            for j in range(m):
                for c in range(B):
                    Y[j * B + c] = y0[c0 + c, j]
                    Z[j * B + c] = y0[c0 + c, j] + d0 / math.sqrt(m)
            K1 = np.empty(m * B)
            K2 = np.empty(m * B)
            K3 = np.empty(m * B)
            K4 = np.empty(m * B)
            YT = np.empty(m * B)
            P = np.empty(9 * B)
            acc = np.zeros(B)
            cnt = 0
            for k in range(n_periods):
                iw = k if omega.shape[1] > 1 else 0
                it = k if torque.shape[1] > 1 else 0
                iz = k if zeta.shape[1] > 1 else 0
                ibb = k if bb.shape[1] > 1 else 0
                for c in range(B):
                    w = omega[c0 + c, iw]
                    h = 2.0 * math.pi / (w * nst)
                    P[0 * B + c] = eps[c0 + c]
                    P[1 * B + c] = te[c0 + c]
                    P[2 * B + c] = te[c0 + c] * w
                    P[3 * B + c] = zeta[c0 + c, iz]
                    P[4 * B + c] = 0.5 * bb[c0 + c, ibb]
                    P[5 * B + c] = torque[c0 + c, it]
                    P[6 * B + c] = h
                    P[7 * B + c] = 0.5 * h
                    P[8 * B + c] = h / 6.0
                _period3(Y, ks, es, ec, P, a_s, a_p, a_r, c_u, f_u, K1, K2, K3, K4, YT)
                if d0 > 0.0:
                    _period3(Z, ks, es, ec, P, a_s, a_p, a_r, c_u, f_u, K1, K2, K3, K4, YT)
                    for c in range(B):
                        d = 0.0
                        for j in range(m):
                            d = d + (Z[j * B + c] - Y[j * B + c]) ** 2
                        d = math.sqrt(d)
                        if d == 0.0:
                            d = d0 * 1e-300
                        if k >= n_trans_lyap:
                            acc[c] += math.log(d / d0)
                        for j in range(m):
                            Z[j * B + c] = Y[j * B + c] + (Z[j * B + c] - Y[j * B + c]) * (d0 / d)
                    if k >= n_trans_lyap:
                        cnt += 1
                kk = k - (n_periods - n_keep)
                if kk >= 0:
                    for j in range(m):
                        for c in range(B):
                            out[c0 + c, kk, j] = Y[j * B + c]
            for c in range(B):
                lyap[c0 + c] = acc[c] / cnt if cnt > 0 else np.nan

    @njit(cache=True)
    def _dense_numba(y0, w, tq, zt, b, eps, te, ks, es, ec, a_s, a_p, a_r, c_u, f_u, n_periods, out):
        m = y0.shape[0]
        nst = ks.shape[0]
        npl = f_u.shape[0] - 1
        y = y0.copy()
        k1 = np.empty(m)
        k2 = np.empty(m)
        k3 = np.empty(m)
        k4 = np.empty(m)
        yt = np.empty(m)
        fs = np.empty(npl)
        fr = np.empty(npl)
        nq = f_u.shape[0]
        h = 2.0 * math.pi / (w * nst)
        hb = 0.5 * b
        idx = 0
        for j in range(m):
            out[0, j] = y[j]
        for k in range(n_periods):
            for n in range(nst):
                _step(y, n, h, nq, npl, ks, es, ec, eps, te, w, zt, hb, a_s, a_p, a_r, c_u, f_u, tq, fs, fr,
                      k1, k2, k3, k4, yt)
                idx += 1
                for j in range(m):
                    out[idx, j] = y[j]


# ---------------------------------------------------------------------------------------------- numpy
_gap_np = dead_zone  # half backlash hb; the numba kernels use their inlined twin _gap
def _rhs_np(y, n, s, model_c, ks, es, ec, eps, te, w, zt, hb, tq):
    a_s, a_p, a_r, c_u, f_u = model_c
    nq = f_u.shape[0]
    npl = nq - 1
    ted = te * w
    sfs = np.zeros(y.shape[0])
    sfr = np.zeros(y.shape[0])
    fs, fr = [], []
    for i in range(npl):
        xs = y[:, i] - te * es[n, s, i]
        vs = y[:, nq + i] - ted * ec[n, s, i]
        Fs = (1.0 + eps * ks[n, s, i]) * _gap_np(xs, hb) + (zt * c_u[i]) * vs
        j = npl + i
        xr = (y[:, npl] - y[:, i]) - te * es[n, s, j]
        vr = (y[:, nq + npl] - y[:, nq + i]) - ted * ec[n, s, j]
        Fr = (1.0 + eps * ks[n, s, j]) * _gap_np(xr, hb) + (zt * c_u[j]) * vr
        fs.append(Fs)
        fr.append(Fr)
        sfs = sfs + Fs
        sfr = sfr + Fr
    dy = np.empty_like(y)
    dy[:, :nq] = y[:, nq:]
    for i in range(npl):
        dy[:, nq + i] = tq * f_u[i] - (a_s * sfs + a_p[i] * (fs[i] - fr[i]))
    dy[:, nq + npl] = tq * f_u[npl] - (a_s * sfs + a_r * sfr)
    return dy


def _step_np(y, n, h, tables, mc, eps, te, w, zt, hb, tq):
    """One RK4 step (table row n) of every cell; h: step per cell, shape (n_cells,). Same operations as _step."""
    ks, es, ec = tables.ks, tables.es, tables.ec
    hh = (0.5 * h)[:, None]
    hc = h[:, None]
    h6 = (h / 6.0)[:, None]
    k1 = _rhs_np(y, n, 0, mc, ks, es, ec, eps, te, w, zt, hb, tq)
    k2 = _rhs_np(y + hh * k1, n, 1, mc, ks, es, ec, eps, te, w, zt, hb, tq)
    k3 = _rhs_np(y + hh * k2, n, 1, mc, ks, es, ec, eps, te, w, zt, hb, tq)
    k4 = _rhs_np(y + hc * k3, n, 2, mc, ks, es, ec, eps, te, w, zt, hb, tq)
    return y + h6 * (((k1 + 2.0 * k2) + 2.0 * k3) + k4)


def _period_np(y, tables, mc, eps, te, w, zt, hb, tq):
    nst = tables.n_steps
    h = 2.0 * math.pi / (w * nst)
    for n in range(nst):
        y = _step_np(y, n, h, tables, mc, eps, te, w, zt, hb, tq)
    return y


def _cells_numpy(batch: CellBatch, tables: Tables, mc, n_periods, n_keep, d0, n_trans_lyap):
    y = batch.y0.copy()
    nc, m = y.shape
    z = y + d0 / math.sqrt(m)
    out = np.empty((nc, n_keep, m))
    acc = np.zeros(nc)
    cnt = 0
    for k in range(n_periods):
        col = lambda a: a[:, k] if a.shape[1] > 1 else a[:, 0]  # noqa: E731
        w, tq, zt, hb = col(batch.omega), col(batch.torque), col(batch.zeta), 0.5 * col(batch.b)
        y = _period_np(y, tables, mc, batch.eps, batch.te, w, zt, hb, tq)
        if d0 > 0.0:
            z = _period_np(z, tables, mc, batch.eps, batch.te, w, zt, hb, tq)
            d = np.zeros(nc)
            for j in range(m):  # sequential sum, as in the numba kernel
                d = d + (z[:, j] - y[:, j]) ** 2
            d = np.sqrt(d)
            d = np.where(d == 0.0, d0 * 1e-300, d)
            if k >= n_trans_lyap:
                acc += np.log(d / d0)
                cnt += 1
            z = y + (z - y) * (d0 / d)[:, None]
        kk = k - (n_periods - n_keep)
        if kk >= 0:
            out[:, kk, :] = y
    lyap = acc / cnt if cnt > 0 else np.full(nc, np.nan)
    return out, lyap


def _model_consts(model):
    return (float(model.a_sun), np.ascontiguousarray(model.a_planet, dtype=np.float64), float(model.a_ring),
            np.ascontiguousarray(model.c_unit, dtype=np.float64), np.ascontiguousarray(model.f_unit, dtype=np.float64))


def integrate_cells(model, tables: Tables, batch: CellBatch, n_periods: int, n_keep: int,
                    backend: str = "numba", lyapunov_d0: float = 0.0, n_trans_lyap: int = 0,
                    kernel: str = "auto"):
    """Integrate every cell of ``batch`` for ``n_periods`` forcing periods.

    Parameters
    ----------
    model : reduced star model
    tables : per-step tables (:func:`make_tables`)
    batch : per-cell inputs
    n_periods : forcing periods to integrate [-]
    n_keep : number of final once-per-period samples returned [-]
    backend : "numba" or "numpy"
    lyapunov_d0 : if > 0, also integrate a shadow trajectory at this distance and return the largest Lyapunov
        exponent per forcing period (Benettin renormalisation every period) [-]
    n_trans_lyap : periods skipped before averaging the exponent [-]
    kernel : numba only: "auto" (SIMD blocks of 8 cells for three planets, else per cell) or "scalar"

    Returns
    -------
    samples : states at the end of the last ``n_keep`` periods, shape (n_cells, n_keep, 2(N+1)) [-]
    lyap : largest Lyapunov exponent per period [1/period] (NaN if not requested), shape (n_cells,)
    """
    check_choice("backend", backend, ("numba", "numpy"))
    check_choice("kernel", kernel, ("auto", "scalar"))
    n_periods = check_int("n_periods", n_periods, 1)
    n_keep = check_int("n_keep", n_keep, 1, n_periods)
    for name in ("omega", "torque", "zeta", "b"):
        a = getattr(batch, name)
        if a.shape[0] != batch.n_cells or a.shape[1] not in (1, n_periods):
            raise ValueError(f"batch.{name} has shape {a.shape}; expected ({batch.n_cells}, 1 or {n_periods})")
    if np.any(batch.omega <= 0):
        raise ValueError("batch.omega must be > 0")
    mc = _model_consts(model)
    if backend == "numba":
        if not HAVE_NUMBA:  # pragma: no cover
            raise ValueError("backend = 'numba' is invalid: numba is not installed; use 'numpy'")
        nc = batch.n_cells
        args = (tables.ks, tables.es, tables.ec, *mc, n_periods, n_keep, float(lyapunov_d0), int(n_trans_lyap))
        fields = ("y0", "omega", "torque", "zeta", "b", "eps", "te")
        if model.n_planets == 3 and kernel != "scalar":
            npad = (-nc) % BLOCK   # whole SIMD blocks: repeat the last cell, drop the padded results
            bt = batch
            if npad:
                pad = lambda a: np.ascontiguousarray(np.concatenate([a, np.repeat(a[-1:], npad, axis=0)]))  # noqa: E731
                bt = CellBatch(*(pad(getattr(batch, k)) for k in fields))
            out = np.empty((bt.n_cells, n_keep, batch.y0.shape[1]))
            lyap = np.empty(bt.n_cells)
            _cells3_numba(*(getattr(bt, k) for k in fields), *args, out, lyap)
            out, lyap = out[:nc], lyap[:nc]
        else:
            out = np.empty((nc, n_keep, batch.y0.shape[1]))
            lyap = np.empty(nc)
            _cells_numba(*(getattr(batch, k) for k in fields), *args, out, lyap)
        if lyapunov_d0 <= 0:
            lyap[:] = np.nan
        return out, lyap
    out, lyap = _cells_numpy(batch, tables, mc, n_periods, n_keep, float(lyapunov_d0), int(n_trans_lyap))
    if lyapunov_d0 <= 0:
        lyap = np.full(batch.n_cells, np.nan)
    return out, lyap


def integrate_dense(model, tables: Tables, y0, omega: float, torque: float, zeta: float, b: float,
                    eps: float, te: float, n_periods: int, backend: str = "numba"):
    """One trajectory with every step stored (phase portraits, K_v).

    Parameters
    ----------
    model, tables : model and tables
    y0 : initial state [-], shape (2(N+1),)
    omega : ω/ω_n [-]; torque : sun torque [N m]; zeta : damping ratio [-]; b : backlash b0/L [-]
    eps : stiffness fluctuation [-]; te : TE amplitude E/L [-]
    n_periods : periods to integrate [-]
    backend : "numba" or "numpy"; "numba" without a usable numba runs the numpy path (bit-identical) with
        one RuntimeWarning saying why

    Returns
    -------
    tau : dimensionless times [-], shape (n_periods·n_steps + 1,)
    y : states, shape (n_periods·n_steps + 1, 2(N+1))
    """
    check_choice("backend", backend, ("numba", "numpy"))
    y0 = np.ascontiguousarray(np.asarray(y0, dtype=np.float64))
    if backend == "numba" and not HAVE_NUMBA:
        warnings.warn(f"integrate_dense: backend 'numba' is unavailable ({NUMBA_UNAVAILABLE}); using the numpy "
                      "path (same numbers, slower)", RuntimeWarning, stacklevel=2)
    nst = tables.n_steps
    tau = np.arange(n_periods * nst + 1) * (2.0 * math.pi / (omega * nst))
    mc = _model_consts(model)
    if backend == "numba" and HAVE_NUMBA:
        out = np.empty((n_periods * nst + 1, y0.shape[0]))
        _dense_numba(y0, float(omega), float(torque), float(zeta), float(b), float(eps), float(te),
                     tables.ks, tables.es, tables.ec, *mc, int(n_periods), out)
        return tau, out
    # numpy: one cell, every step stored
    out = [y0.copy()]
    y = y0[None, :].copy()
    w = np.array([omega])
    a1 = lambda v: np.array([float(v)])  # noqa: E731
    h = 2.0 * math.pi / (w * nst)
    args = (tables, mc, a1(eps), a1(te), w, a1(zeta), a1(0.5 * b), a1(torque))
    for _ in range(n_periods):
        for n in range(nst):
            y = _step_np(y, n, h, *args)
            out.append(y[0].copy())
    return tau, np.array(out)
