"""The ROSS peer-benchmark rotors through the general linear formulation: frequencies and time responses.

The reference rotors of :mod:`gearbox_mbs.catalog.gearboxes.ross_reference_rotor` are ordinary gear trains
(:func:`~gearbox_mbs.catalog.gearboxes.ross_reference_rotor.geared_train`: gears of given mass and inertia, a
mesh of law 'linear', bearings in x, y only) assembled by :func:`gearbox_mbs.mbs.linear_model.assemble_linear_model`
with a drive gain of 0 (free spin, as ROSS) and no load torque:

* natural frequencies: the model's M, K (meshes at their stiffness) and gyroscopic matrix G
  (:func:`gearbox_mbs.frequency.modes.natural_frequencies`); the Campbell diagram also through the frequency
  domain's :func:`gearbox_mbs.frequency.campbell.campbell` (:func:`campbell_diagram`);
* time responses: :func:`gearbox_mbs.mbs.linear_model.integrate_linear` (Exudyn's Newmark on the sparse
  superelement) under the case's excitations as :class:`~gearbox_mbs.mbs.linear_model.GearLoad` s — a rotating
  unbalance force and a torque ripple on gear 1 (:func:`time_response`);
* the independent check of that integration: a numpy Newmark of the same (integrated) matrices with the mesh
  as a rank-one update per step (:func:`newmark_time_response`).

Results and sources: ``validation/ross.md``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R
from gearbox_mbs.errors import check_real, ParameterError
from gearbox_mbs.fem.shaft_fe import UX, UY
from gearbox_mbs.frequency.campbell import campbell as _campbell, Campbell
from gearbox_mbs.frequency.linearisation import loaded_state
from gearbox_mbs.frequency.modes import frequencies_over_speed, natural_frequencies
from gearbox_mbs.inputs.scenario import ramp, Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.mbs.linear_model import assemble_linear_model, GearLoad, integrate_linear

CHANNELS = ("gear1.x", "gear1.y", "gear2.x", "gear2.y", "mesh_deflection")
#: condensation cut-offs of the time-response case [Hz]: with the constant mesh stiffness the gearbox default
#: (10 kHz, 30× the 333 Hz mesh frequency; the responses agree with the full FE system to 2e-5 of their peak);
#: ROSS's potential-energy TVMS jumps by 47 % within one table interval and excites fixed-interface modes up to
#: ≈ 20 kHz — at 10 kHz the mesh deflection's RMS moves by 0.14 % against the full FE system, at 20 kHz by 0.002 %
CUTOFF_HZ = dict(const=10000.0, tvms=20000.0)


def linear_model(train, speed_rpm: float, loads=(), cutoff_hz: float | None = None, dt: float | None = None,
                 t_end: float = 0.2, newton_rtol: float = 1e-8):
    """The linear model of a reference train spinning freely at ``speed_rpm`` [1/min] (drive gain 0, no load
    torque, Newmark β = 1/4, γ = 1/2 at the fixed step ``dt`` [s], Newton to ``newton_rtol`` [-]), with
    ``loads`` (:class:`GearLoad`) and the condensation ``cutoff_hz`` [Hz] (None: the full FE system)."""
    solver = SolverSettings(method="newmark", dt=dt, newton_rtol=newton_rtol, adaptive_step=False)
    sc = Scenario(name="ross-reference", speed_rpm=speed_rpm, torque=0.0, torque_ramp_s=0.0, t_end=t_end,
                  steady_start=0.0, solver=solver)
    return assemble_linear_model(train, sc, drive_frequency=0.0, cutoff_hz=cutoff_hz, loads=loads)


#: assembly speed of the modal models [1/min] (G is scaled to each requested speed)
_MODAL_RPM = 1000.0


def geared_frequencies(rotor, speed_rpm: float = 0.0, n_modes: int = 24) -> dict:
    """Natural frequencies [Hz] of the geared rotor at ``speed_rpm`` [1/min] of shaft 1 (``f_hz``, ``energy``
    shares, ``n_dof``): :func:`gearbox_mbs.frequency.modes.natural_frequencies` of its full FE model."""
    return natural_frequencies(linear_model(R.geared_train(rotor), _MODAL_RPM), speed_rpm, n_modes)


def single_frequencies(shaft_params, n_modes: int = 24, speed_rpm: float = 0.0) -> dict:
    """Natural frequencies [Hz] of the single reference shaft at ``speed_rpm`` [1/min] (as :func:`geared_frequencies`)."""
    return natural_frequencies(linear_model(R.single_train(shaft_params), _MODAL_RPM), speed_rpm, n_modes)


def campbell(rotor, speeds_rpm, n_modes: int = 12) -> np.ndarray:
    """Natural frequencies [Hz] (len(speeds_rpm), n_modes) of the geared rotor over shaft-1 speeds ``speeds_rpm``
    [1/min]: one assembly, the gyroscopic matrix scaled per speed."""
    return frequencies_over_speed(linear_model(R.geared_train(rotor), _MODAL_RPM), speeds_rpm, n_modes)


def campbell_diagram(rotor, speeds_rpm, n_modes: int = 12) -> Campbell:
    """The geared rotor's Campbell diagram through the frequency-domain code over shaft-1 speeds ``speeds_rpm``
    [1/min]: :func:`gearbox_mbs.frequency.campbell.campbell` of its unloaded state
    (:func:`~gearbox_mbs.frequency.linearisation.loaded_state`: a mesh of law 'linear', no torque), modes followed
    by their shapes, the GMF and shaft orders and their crossings."""
    return _campbell(loaded_state(linear_model(R.geared_train(rotor), _MODAL_RPM)), speeds_rpm, n_modes)


def torque_ripple(case):
    """``t [s] -> T`` [N·m]: T₀ r(t) sin(2π f_T t) on gear 1 (cosine ramp r over ``case.ramp_s``)."""
    w = 2 * math.pi * case.torque_frequency_hz

    def torque(t):
        return case.torque_amplitude * ramp(t, case.ramp_s) * math.sin(w * t)
    return torque


def rotating_force(case):
    """``t [s] -> (Fx, Fy)`` [N]: m e Ω² r(t) (cos(Ωt + φ), sin(Ωt + φ)) with a cosine ramp r over ``case.ramp_s``."""
    om = case.omega
    amp = case.unbalance_kgm * om * om

    def force(t):
        r = ramp(t, case.ramp_s)
        ph = om * t + case.phase
        return amp * r * math.cos(ph), amp * r * math.sin(ph)
    return force


def case_loads(case) -> list:
    """The case's excitations as gear loads: the rotating unbalance force and the torque ripple on gear 1."""
    force, torque = rotating_force(case), torque_ripple(case)

    def load(t):
        fx, fy = force(t)
        return fx, fy, 0.0, 0.0, 0.0, torque(t)
    return [GearLoad("gear1", load)]


def tvms_table(theta, k, refine: int = 10) -> tuple:
    """ROSS's stiffness over one mesh period (``theta`` = linspace(0, 2π/z₁, N) [rad] including the end point,
    ``k`` [N/m], interpolated by ROSS with np.interp of the angle modulo the period) as a ``Mesh.stiffness_table``
    of ``refine`` × (N − 1) equally spaced values: the same interpolant, except where ROSS's table is not periodic
    (k[N−1] ≠ k[0], a jump at the period end) — there over the last 1/(refine (N − 1)) of the period only."""
    th, kv = np.asarray(theta, float), np.asarray(k, float)
    N = len(th) - 1
    if N < 2 or np.max(np.abs(np.diff(th) - th[-1] / N)) > 1e-9 * th[-1]:
        raise ParameterError("theta", f"{len(th)} points", "must be equally spaced from 0 to one mesh period")
    n = N * int(refine)
    return tuple(np.interp(np.arange(n) * th[-1] / n, th, kv))


def _steps(case, dt, t_end) -> tuple[float, float]:
    t_end = case.t_end if t_end is None else t_end
    dt = check_real("dt", dt, 0.0, None, lo_open=True, unit="s")
    check_real("t_end", t_end, 0.0, None, unit="s")
    if int(round(t_end / dt)) < 1:
        raise ParameterError("t_end", t_end, f"must span at least one step dt = {dt:g} s")
    return dt, t_end


def case_model(rotor, case, dt: float, stiffness_table=None, gears=None, t_end: float | None = None,
               cutoff_hz: float | None | str = "auto", newton_rtol: float = 1e-6):
    """The linear model of the time-response case: the geared train with the case's bearing and mesh damping,
    mesh stiffness (``stiffness_table`` [N/m] or the rotor's constant one), gear override ``gears`` ((mass [kg],
    I_d, I_p [kg·m²]) × 2) and excitations, at Δt = ``dt`` [s] up to ``t_end`` [s], condensed at ``cutoff_hz``
    [Hz] ('auto': :data:`CUTOFF_HZ` of the constant or tabulated stiffness; None: the full FE system)."""
    dt, t_end = _steps(case, dt, t_end)
    if cutoff_hz == "auto":
        cutoff_hz = CUTOFF_HZ["const" if stiffness_table is None else "tvms"]
    train = R.geared_train(rotor, gears=gears, stiffness_table=stiffness_table, bearing_c=case.bearing_c,
                           mesh_damping_ratio=case.mesh_damping_ratio)
    return linear_model(train, case.speed_rpm, case_loads(case), cutoff_hz=cutoff_hz, dt=dt, t_end=t_end,
                        newton_rtol=newton_rtol)


def _response(case, t, ch: dict, **info) -> dict:
    """Result dict: ``time``, ``channels``, their ``rms`` and ``mean`` over t ≥ ``case.steady_start`` (all of a
    shorter run), ``s_per_step`` [s] and ``info`` (``wall_s``, ``steps``, …)."""
    win = t >= case.steady_start - 1e-12
    if not win.any():
        win[:] = True
    return dict(time=t, channels=ch, rms={k: float(np.sqrt(np.mean(x[win] ** 2))) for k, x in ch.items()},
                mean={k: float(np.mean(x[win])) for k, x in ch.items()},
                s_per_step=info["wall_s"] / max(info["steps"], 1), **info)


def _gear_rows(model) -> dict:
    """Physical coordinate of each channel's displacement (gear centres x, y)."""
    g1, g2 = (model.offsets[model.gear_half_nodes[(g, "L")]] for g in ("gear1", "gear2"))
    return {"gear1.x": g1 + UX, "gear1.y": g1 + UY, "gear2.x": g2 + UX, "gear2.y": g2 + UY}


def time_response(rotor, case, dt: float, stiffness_table=None, gears=None, t_end: float | None = None,
                  cutoff_hz: float | None | str = "auto", newton_rtol: float = 1e-6, model=None) -> dict:
    """Time response of the geared rotor under the case's excitations: :func:`integrate_linear` (Exudyn Newmark).

    Parameters as :func:`case_model` (``model``: a prebuilt :func:`case_model` to reuse). Returns ``time`` (N,),
    ``channels`` ``gear1.x/y``, ``gear2.x/y`` [m] and ``mesh_deflection`` δ along the line of action [m], their
    ``rms`` and ``mean`` over the steady window, ``wall_s`` (integration only), ``build_s``, ``s_per_step``,
    ``steps``, ``dt``, ``status``, ``n_coordinates`` (integrated), ``n_dof`` (physical), ``newton_per_step``.
    """
    t0 = time.perf_counter()
    model = model or case_model(rotor, case, dt, stiffness_table, gears, t_end, cutoff_hz, newton_rtol)
    build_s = time.perf_counter() - t0
    raw = integrate_linear(model, model.scenario.solver, model.scenario.t_end, quiet=True)
    t = raw["time"]
    ch = {}
    for name, row in _gear_rows(model).items():
        node = next(k for k, o in model.offsets.items() if o <= row < o + 6)
        ch[name] = raw["coordinates"][node][0][:, row - model.offsets[node]]
    hm = model.half_meshes[0]
    W = np.hstack([raw["coordinates"][hm.node1][0], raw["coordinates"][hm.node2][0]])
    ch["mesh_deflection"] = W @ hm.law.b
    st = raw["stats"]
    return _response(case, t, ch, wall_s=st["wall_s"], build_s=build_s, steps=st["steps"], dt=st["dt"],
                     status=raw["status"], n_coordinates=int(model.n_solved), n_dof=int(model.n),
                     newton_per_step=st["newton_per_step"], method="exudyn-newmark")


def newmark_time_response(rotor, case, dt: float, stiffness_table=None, gears=None, t_end: float | None = None,
                          cutoff_hz: float | None | str = "auto", model=None) -> dict:
    """The same response as :func:`time_response` from a numpy Newmark (β = 1/4, γ = 1/2) of the same integrated
    matrices — the independent check of Exudyn's integration of the general model.

    M ẅ + (C + Δc(t) b bᵀ) ẇ + (K + Δk(t) b bᵀ) w = f(t) (K, C with the mesh at its mean k̄, c̄; Δk = k − k̄):
    the effective Newmark matrix is inverted once and the mesh's variation enters each step as a rank-one update
    (Sherman–Morrison); k(t), c(t), the mesh row b and the gear loads f(t) are read from the model's own mesh law
    and loads. Same parameters and dict.
    """
    t0 = time.perf_counter()
    model = model or case_model(rotor, case, dt, stiffness_table, gears, t_end, cutoff_hz)
    dt = model.scenario.solver.dt
    n_steps = int(round(model.scenario.t_end / dt))
    M, K, C, _ = (A.toarray() for A in model.solved_matrices())
    n = M.shape[0]
    hm = model.half_meshes[0]
    law = hm.law
    v = np.zeros(n)
    v[model.solved_index(np.concatenate([model.block(hm.node1), model.block(hm.node2)]))] = law.b
    t = np.arange(n_steps + 1) * dt
    kc = np.array([law.stiffness_damping(tt) for tt in t]) - np.array(law.matrix_part())[None, :]
    kk, cc = kc[:, 0], kc[:, 1]
    (o, share, fn), = model.gear_loads
    idx = model.solved_index(o + np.arange(6))
    F = share * np.array([fn(tt) for tt in t])
    beta, gamma = 0.25, 0.5
    a0, a1 = 1.0 / (beta * dt * dt), gamma / (beta * dt)
    a2, a3 = 1.0 / (beta * dt), 0.5 / beta - 1.0
    b1, b2 = gamma / beta - 1.0, dt * (0.5 * gamma / beta - 1.0)
    Sinv = np.linalg.inv(K + a1 * C + a0 * M)
    A_m, A_c = Sinv @ M, Sinv @ C
    Sv = Sinv @ v
    vSv = float(v @ Sv)
    SF = np.ascontiguousarray(Sinv[:, idx])
    build_s = time.perf_counter() - t0
    w0 = time.perf_counter()
    W = np.zeros((n_steps + 1, n))
    u, ud = np.zeros(n), np.zeros(n)
    f0 = np.zeros(n)
    f0[idx] = F[0]
    udd = np.linalg.solve(M, f0 - C @ ud - K @ u - kk[0] * v * (v @ u))
    for m_ in range(1, n_steps + 1):
        pm = a0 * u + a2 * ud + a3 * udd
        pc = a1 * u + b1 * ud + b2 * udd
        y = SF @ F[m_] + A_m @ pm + A_c @ pc + Sv * (cc[m_] * (v @ pc))
        s_ = kk[m_] + a1 * cc[m_]
        un = y - Sv * (s_ * (v @ y) / (1.0 + s_ * vSv))
        uddn = a0 * (un - u) - a2 * ud - a3 * udd
        ud = ud + dt * ((1.0 - gamma) * udd + gamma * uddn)
        u, udd = un, uddn
        W[m_] = u
    wall = time.perf_counter() - w0
    ch = {name: model.physical(W, [row])[:, 0] for name, row in _gear_rows(model).items()}
    ch["mesh_deflection"] = W @ v
    return _response(case, t, ch, wall_s=wall, build_s=build_s, steps=n_steps, dt=dt, status="ok",
                     n_coordinates=n, n_dof=int(model.n), newton_per_step=0.0, method="numpy-newmark")
