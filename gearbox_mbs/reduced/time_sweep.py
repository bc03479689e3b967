"""Time-integration frequency sweeps of a :class:`~gearbox_mbs.reduced.harmonic_balance.PeriodicSystem`.

Up or down sweeps in Ω with the state carried over from one frequency to the next (the physical velocity
dx/dt̄ is kept when Ω changes), integrating whole excitation periods so that the phase is continuous.
Two integrators: a fixed-step classical Runge–Kutta (RK4) kernel, compiled with numba when available
(set ``GEARBOX_MBS_NUMBA=0`` for the plain numpy/python path — same code, slow), and scipy's
``solve_ivp`` (adaptive, for an independent check). The equation is integrated in τ = Ω t̄ with
v = dx/dτ; see :mod:`gearbox_mbs.reduced.harmonic_balance` for the form.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from gearbox_mbs.errors import check_choice, check_int, check_real
from gearbox_mbs.reduced.backlash import NONLINEARITIES
from gearbox_mbs.reduced.harmonic_balance import amplitude_of, FourierSeries, HarmonicBalance, MEASURES, PeriodicSystem


def _rhs(j, x, v, omega, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, delta, g, force, acc):
    """Acceleration d²x/dτ² at table index j (τ = j h/2) of the input tables."""
    n, m = W.shape
    for jj in range(m):
        d = -et[j, jj]
        for i in range(n):
            d += W[i, jj] * x[i]
        delta[jj] = d
        b = bt[j, jj]
        if code == 0:  # nopython twins of gearbox_mbs.reduced.backlash.NONLINEARITIES (codes 0, 1, 2)
            if d > b:
                f = d - b
            elif d < -b:
                f = d + b
            else:
                f = 0.0
        elif code == 1:
            f = d * d * d
        else:
            f = d
        g[jj] = kt[j, jj] * f - omega * cm[jj] * edt[j, jj]
    for i in range(n):
        s = Ft[j, i]
        for k in range(n):
            s -= omega * C[i, k] * v[k] + K[i, k] * x[k]
        for jj in range(m):
            s -= W[i, jj] * g[jj]
        force[i] = s
    w2 = 1.0 / (omega * omega)
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += Minv[i, k] * force[k]
        acc[i] = s * w2


def _rk4_periods(z, omega, n_periods, steps, n_record, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, rec):
    """Advance z = (x, v) by ``n_periods`` periods of τ with ``steps`` RK4 steps each; the inputs are
    tabulated at τ = j h/2, j = 0 … 2·steps − 1 (h = 2π/steps). Write δ of the last ``n_record`` periods
    to ``rec`` (n_record·steps, m) at the step starts."""
    n, m = W.shape
    h = 2.0 * np.pi / steps
    nt = 2 * steps
    x = z[:n].copy()
    v = z[n:].copy()
    delta = np.empty(m); g = np.empty(m); force = np.empty(n)  # noqa: E702
    a1 = np.empty(n); a2 = np.empty(n); a3 = np.empty(n); a4 = np.empty(n)  # noqa: E702
    xt = np.empty(n)
    v2 = np.empty(n); v3 = np.empty(n); v4 = np.empty(n)  # noqa: E702
    first_rec = n_periods - n_record
    for p in range(n_periods):
        for s in range(steps):
            j0 = 2 * s
            j1 = j0 + 1
            j2 = (j0 + 2) % nt
            _rhs(j0, x, v, omega, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, delta, g, force, a1)
            if p >= first_rec:
                r = (p - first_rec) * steps + s
                for jj in range(m):
                    rec[r, jj] = delta[jj]
            for i in range(n):
                xt[i] = x[i] + 0.5 * h * v[i]
                v2[i] = v[i] + 0.5 * h * a1[i]
            _rhs(j1, xt, v2, omega, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, delta, g, force, a2)
            for i in range(n):
                xt[i] = x[i] + 0.5 * h * v2[i]
                v3[i] = v[i] + 0.5 * h * a2[i]
            _rhs(j1, xt, v3, omega, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, delta, g, force, a3)
            for i in range(n):
                xt[i] = x[i] + h * v3[i]
                v4[i] = v[i] + h * a3[i]
            _rhs(j2, xt, v4, omega, Minv, C, K, W, kt, et, edt, bt, Ft, cm, code, delta, g, force, a4)
            for i in range(n):
                x[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i])
                v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
    out = np.empty(2 * n)
    out[:n] = x
    out[n:] = v
    return out


_KERNEL = None


def _kernel():
    """The RK4 kernel: numba-compiled (cached on disk) unless GEARBOX_MBS_NUMBA=0 or numba is missing.

    ``register_jitable`` lets nopython code call the module's own :func:`_rhs` (plain python calls are unchanged),
    so the compiled kernel is :func:`_rk4_periods` itself: no copy of the function with patched globals. (A
    closure over a compiled ``_rhs`` would work too, but numba keys its disk cache on the pickled closure,
    which holds a per-process id: it recompiled, ~5 s, in every process.)"""
    global _KERNEL
    if _KERNEL is None:
        fn = _rk4_periods
        if os.environ.get("GEARBOX_MBS_NUMBA", "1") != "0":
            try:
                import numba
                from numba.extending import register_jitable
                register_jitable(_rhs)
                fn = numba.njit(cache=True)(_rk4_periods)
            except ImportError:  # pragma: no cover - numba is a dependency
                fn = _rk4_periods
        _KERNEL = fn
    return _KERNEL


def _period_defect(rec, per: int) -> float:
    """max |δ(τ + 2π) − δ(τ)| / max |δ − mean| over a record with ``per`` samples per period."""
    scale = float(np.max(np.abs(rec - rec.mean(axis=0))))
    return float(np.max(np.abs(rec[per:] - rec[:-per]))) / max(scale, 1e-300)


def _record_measures(rec, per: int, n_record: int, measure: str) -> tuple[float, float, float]:
    """Amplitude, spread (amplitude difference of the record's two halves) and period defect of a record of
    ``n_record`` periods with ``per`` samples each [-]."""
    half = n_record // 2 * per
    spread = abs(amplitude_of(rec[:half], measure) - amplitude_of(rec[half:], measure))
    return amplitude_of(rec, measure), spread, _period_defect(rec, per)


def _arrays(system: PeriodicSystem, steps: int):
    """Kernel arguments: matrices and the input tables at τ = j h/2 (h = 2π/steps)."""
    s = system
    tau = np.arange(2 * steps) * (np.pi / steps)
    ed = s.e.derivative()
    return (np.linalg.inv(s.M), s.C, s.K, s.W, s.k(tau), s.e(tau), ed(tau), s.b(tau), s.F(tau), s.c_mesh,
            NONLINEARITIES[s.nonlinearity][2])


def contact_state(system: PeriodicSystem, omega: float) -> np.ndarray:
    """Initial state (x, dx/dτ) at τ = 0 from the permanent-contact linear periodic solution."""
    hb = HarmonicBalance(system, max(1, system.F.n_harmonics, system.k.n_harmonics, system.e.n_harmonics))
    return hb.state_at_zero(hb.contact_guess(omega))


@dataclass
class SweepResult:
    """Time-integration sweep (dimensionless).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequency ratios in sweep order.
    amplitude : numpy.ndarray
        Steady amplitude in ``measure`` of the mesh deflection over the recorded periods.
    spread : numpy.ndarray
        Difference of the amplitude between the two halves of the record (≈ 0 for a settled orbit;
        large for quasi-periodic or chaotic motion or an unfinished transient).
    period_defect : numpy.ndarray
        max |δ(τ + 2π) − δ(τ)| over the record divided by max |δ − mean δ|: ≈ 0 for a period-1 orbit (the HB
        solution type), O(1) after a period doubling.
    final_state : numpy.ndarray
        State (x, dx/dτ) at the end.
    method, measure : str
    stats : dict
        Wall time, steps.
    """

    omega: np.ndarray
    amplitude: np.ndarray
    spread: np.ndarray
    final_state: np.ndarray
    method: str
    measure: str
    stats: dict = field(default_factory=dict)
    period_defect: np.ndarray | None = None


def sweep_rk4(system: PeriodicSystem, omegas, steps_per_period: int = 256, n_transient: int = 100,
              n_record: int = 4, z0=None, measure: str = "max", quiet: bool = True) -> SweepResult:
    """Fixed-step RK4 sweep over ``omegas`` (in the given order) with the state carried over.

    Parameters
    ----------
    system : PeriodicSystem
        System to integrate.
    omegas : array_like
        Frequency ratios Ω in sweep order (increasing = up sweep) [dimensionless].
    steps_per_period : int
        RK4 steps per excitation period [-].
    n_transient : int
        Periods integrated at each Ω before recording [-].
    n_record : int
        Recorded periods (even ≥ 2, for the spread check) [-].
    z0 : array_like, optional
        Initial state (x, dx/dτ) at the first Ω [dimensionless]; default :func:`contact_state`.
    measure : {'max', 'half-pp', 'rms'}
        Amplitude measure.
    quiet : bool
        Suppress the progress bar.
    """
    omegas = np.asarray(omegas, dtype=float)
    steps = check_int("steps_per_period", steps_per_period, 8)
    n_tr = check_int("n_transient", n_transient, 0)
    n_rec = check_int("n_record", n_record, 2)
    check_choice("measure", measure, MEASURES)
    for o in omegas:
        check_real("omega", o, 0, None, lo_open=True)
    arrs = _arrays(system, steps)
    kern = _kernel()
    n, m = system.n_dof, system.n_elements
    z = contact_state(system, omegas[0]) if z0 is None else np.array(z0, dtype=float)
    amp = np.empty(omegas.size)
    spread = np.empty(omegas.size)
    rec = np.empty((n_rec * steps, m))
    pdef = np.empty(omegas.size)
    t0 = time.perf_counter()
    it = range(omegas.size)
    if not quiet:
        from tqdm.auto import tqdm
        it = tqdm(it, desc="RK4 sweep", unit="Ω", leave=False)
    prev = omegas[0]
    for i in it:
        om = omegas[i]
        z[n:] *= prev / om  # keep dx/dt̄
        prev = om
        z = kern(z, om, n_tr + n_rec, steps, n_rec, *arrs, rec)
        amp[i], spread[i], pdef[i] = _record_measures(rec, steps, n_rec, measure)
    wall = time.perf_counter() - t0
    return SweepResult(omegas, amp, spread, z, "rk4", measure,
                       {"wall_s": wall, "steps": int(omegas.size * (n_tr + n_rec) * steps),
                        "steps_per_period": steps, "n_transient": n_tr, "n_record": n_rec}, pdef)


def sweep_solve_ivp(system: PeriodicSystem, omegas, n_transient: int = 100, n_record: int = 4,
                    samples_per_period: int = 256, z0=None, measure: str = "max", method: str = "RK45",
                    rtol: float = 1e-8, atol: float = 1e-10, quiet: bool = True) -> SweepResult:
    """Same sweep as :func:`sweep_rk4` with scipy's adaptive ``solve_ivp`` (independent check).

    Parameters are those of :func:`sweep_rk4`, plus ``samples_per_period`` (record resolution) [-],
    ``method`` (a solve_ivp method name), ``rtol`` and ``atol`` [-] (tolerances of the state).
    """
    from scipy.integrate import solve_ivp

    omegas = np.asarray(omegas, dtype=float)
    check_choice("measure", measure, MEASURES)
    n_tr = check_int("n_transient", n_transient, 0)
    n_rec = check_int("n_record", n_record, 2)
    sp = check_int("samples_per_period", samples_per_period, 8)
    s = system
    f, _, _ = NONLINEARITIES[s.nonlinearity]
    Minv = np.linalg.inv(s.M)
    n, m = s.n_dof, s.n_elements
    ed = s.e.derivative()
    # all inputs in one coefficient matrix: rows [k (m), e (m), e' (m), b (m), F (n)]
    inp = FourierSeries.stack([s.k, s.e, ed, s.b, s.F])
    Cc, Cs = inp.cos, inp.sin
    ls = np.arange(inp.n_harmonics + 1)

    def inputs(tau):
        return Cc @ np.cos(ls * tau) + Cs @ np.sin(ls * tau)

    def rhs(tau, z, om):
        x, v = z[:n], z[n:]
        u = inputs(tau)
        k, e, de, b, F = u[:m], u[m:2 * m], u[2 * m:3 * m], u[3 * m:4 * m], u[4 * m:]
        g = k * f(x @ s.W - e, b) - om * s.c_mesh * de
        force = F - om * (s.C @ v) - s.K @ x - s.W @ g
        return np.concatenate([v, Minv @ force / om ** 2])

    z = contact_state(s, omegas[0]) if z0 is None else np.array(z0, dtype=float)
    amp = np.empty(omegas.size)
    spread = np.empty(omegas.size)
    pdef = np.empty(omegas.size)
    nfev = 0
    t0 = time.perf_counter()
    it = range(omegas.size)
    if not quiet:
        from tqdm.auto import tqdm
        it = tqdm(it, desc="solve_ivp sweep", unit="Ω", leave=False)
    prev = omegas[0]
    T = 2 * np.pi
    for i in it:
        om = omegas[i]
        z[n:] *= prev / om
        prev = om
        if n_tr:
            sol = solve_ivp(rhs, (0.0, n_tr * T), z, method=method, rtol=rtol, atol=atol, args=(om,))
            nfev += sol.nfev
            z = sol.y[:, -1]
        te = np.arange(n_rec * sp) * (T / sp)
        sol = solve_ivp(rhs, (0.0, n_rec * T), z, method=method, rtol=rtol, atol=atol, args=(om,),
                        t_eval=np.append(te, n_rec * T))
        nfev += sol.nfev
        z = sol.y[:, -1]
        x = sol.y[:n, :-1].T
        delta = x @ s.W - s.e(te)
        amp[i], spread[i], pdef[i] = _record_measures(delta, sp, n_rec, measure)
    wall = time.perf_counter() - t0
    return SweepResult(omegas, amp, spread, z, f"solve_ivp-{method}", measure,
                       {"wall_s": wall, "nfev": int(nfev), "rtol": rtol, "atol": atol}, pdef)
