"""Time integration of a built model: sensors, Newmark / generalized-α, progress bar, failure handling."""

from __future__ import annotations

import contextlib
import io
import time
import warnings

import numpy as np

from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.mbs.lie_group import euler_parameter_coordinates

MIN_STEPS_PER_MESH = 40


def simulation_settings(n_steps: int, dt: float, *, method: str = "generalized-alpha", newton_rtol: float = 1e-4,
                        newton_atol: float = 1e-10, newton_max_iter: int = 25, modified_newton: bool = True,
                        jacobian_every_step: bool = False, newton_contractivity: float = 0.1,
                        spectral_radius: float = 0.8, adaptive_step: bool = False, threads: int = 1):
    """Exudyn settings for ``n_steps`` fixed steps of ``dt`` [s]: Newmark (β = ¼, γ = ½, index-2 constraints)
    or generalized-α (ρ∞ = ``spectral_radius``), in-memory sensors, sparse solver, no console output."""
    import exudyn as exu

    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.numberOfSteps = n_steps
    ti.endTime = n_steps * dt
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.adaptiveStep = adaptive_step
    ti.newton.relativeTolerance = newton_rtol
    ti.newton.absoluteTolerance = newton_atol
    ti.newton.maxIterations = newton_max_iter
    ti.newton.useModifiedNewton = modified_newton
    ti.newton.modifiedNewtonJacUpdatePerStep = bool(jacobian_every_step)
    ti.newton.modifiedNewtonContractivity = newton_contractivity
    ga = ti.generalizedAlpha
    if method == "newmark":
        ga.useNewmark = True
        ga.newmarkBeta = 0.25
        ga.newmarkGamma = 0.5
        ga.spectralRadius = 1.0
        # plain Newmark with index-3 Euler-parameter constraints drifts on spinning bodies (diverged after
        # ≈ 6 revolutions here); the index-2 (velocity-level) form keeps it stable
        ga.useIndex2Constraints = True
    else:
        ga.useNewmark = False
        ga.spectralRadius = spectral_radius
    ga.computeInitialAccelerations = True
    s.solution.file.write = False
    s.solution.sensors.writePeriod = dt * 0.999
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.show.statistics = False
    s.show.computationTime = False
    s.parallel.numberOfThreads = threads
    return s


def run_dynamic(mbs, settings) -> dict:
    """Run Exudyn's implicit dynamic solver (generalized-α / Newmark) on an assembled ``mbs`` with
    ``settings`` (:func:`simulation_settings`), never raising on a solver failure.

    Returns ``status`` 'ok' | 'failed', ``message`` (why it failed), ``wall_s`` / ``cpu_s`` of the solve [s],
    ``newton_iterations`` and ``jacobians`` (totals; −1 if Exudyn does not report them) and
    ``solver_output`` (Exudyn's console text, kept off stdout so that ``--json`` stays one object).
    """
    import exudyn as exu

    status, message = "ok", ""
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            ok = exu.SolveDynamic(mbs, settings, solverType=exu.DynamicSolverType.GeneralizedAlpha,
                                  showHints=False, showCausingItems=False)
        if not ok:
            status, message = "failed", "Newton iteration did not converge"
    except Exception as err:  # Exudyn raises on solver failure in some configurations
        status, message = "failed", f"{type(err).__name__}: {err}"
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    newton_its, jacobians = -1, -1
    try:
        itd = mbs.sys["dynamicSolver"].it
        newton_its, jacobians = int(itd.newtonStepsCount), int(itd.newtonJacobiCount)
    except Exception:
        pass
    return dict(status=status, message=message, wall_s=wall, cpu_s=cpu, newton_iterations=newton_its,
                jacobians=jacobians, solver_output=buf.getvalue().strip())


def settings_for(solver: SolverSettings, n_steps: int, dt: float):
    """:func:`simulation_settings` of a :class:`~gearbox_mbs.inputs.solver.SolverSettings` for ``n_steps`` of
    ``dt`` [s]."""
    return simulation_settings(n_steps, dt, method=solver.method, newton_rtol=solver.newton_rtol,
                               newton_max_iter=solver.newton_max_iter, modified_newton=solver.modified_newton,
                               jacobian_every_step=solver.jacobian_every_step,
                               newton_contractivity=solver.newton_contractivity,
                               spectral_radius=solver.spectral_radius, adaptive_step=solver.adaptive_step,
                               threads=solver.threads)


def run_with_progress(mbs, settings, n_steps: int, dt: float, quiet: bool = False) -> dict:
    """Assemble ``mbs`` and :func:`run_dynamic` it with a progress bar over the ``n_steps`` steps of ``dt``
    [s] (none with ``quiet``)."""
    bar = None
    if not quiet:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_steps, desc="time integration", unit="step", mininterval=0.5)
    state = {"last": 0}

    def pre_step(mbs_, t):
        if bar is not None:
            k = int(t / dt + 0.5)
            if k - state["last"] >= 50:
                bar.update(k - state["last"])
                state["last"] = k
        return True

    mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    run = run_dynamic(mbs, settings)
    if bar is not None:
        bar.update(max(n_steps - state["last"], 0) if run["status"] == "ok" else 0)
        bar.close()
    return run


def time_step(model, solver: SolverSettings) -> float:
    """Δt [s]: ``solver.dt`` or one mesh period / ``steps_per_mesh``; warns when < 40 steps per period."""
    fm = model.mesh_frequency
    if solver.dt is not None:
        dt = solver.dt
    else:
        dt = 1.0 / (fm * solver.steps_per_mesh) if fm > 0 else 1e-4
    if fm > 0 and 1.0 / (fm * dt) < MIN_STEPS_PER_MESH - 1e-9:
        warnings.warn(f"time step {dt:.3g} s gives {1.0 / (fm * dt):.1f} steps per mesh period "
                      f"(< {MIN_STEPS_PER_MESH}): mesh-frequency results will be inaccurate", RuntimeWarning,
                      stacklevel=2)
    return dt


def integrate(model, solver: SolverSettings, t_end: float, quiet: bool = False) -> dict:
    """Run the time integration of ``model`` up to ``t_end`` [s].

    Returns a dict with ``time`` (N,), ``nodes`` {(shaft, i): (q (N,7), q_t (N,7))}, ``bearing_force``
    {name: (N,3)}, ``status`` 'ok'|'failed', ``message``, ``t_reached`` [s], ``stats`` {steps,
    newton_iterations, wall_s, dt}.
    """
    import exudyn as exu
    import exudyn.itemInterface as eii

    mbs = model.mbs
    dt = time_step(model, solver)
    n_steps = int(round(t_end / dt))
    # ---- sensors
    wanted = set(model.gear_half_nodes.values()) | {model.drive_node} | set(model.load_nodes)
    node_sensors = {}
    for key in sorted(wanted):
        nn = model.node(*key)
        node_sensors[key] = (
            mbs.AddSensor(eii.SensorNode(nodeNumber=nn, storeInternal=True, writeToFile=False,
                                         outputVariableType=exu.OutputVariableType.Coordinates)),
            mbs.AddSensor(eii.SensorNode(nodeNumber=nn, storeInternal=True, writeToFile=False,
                                         outputVariableType=exu.OutputVariableType.Coordinates_t)))
    bearing_sensors = {name: mbs.AddSensor(eii.SensorObject(objectNumber=o, storeInternal=True, writeToFile=False,
                                                            outputVariableType=exu.OutputVariableType.Force))
                       for name, o in model.bearing_objects.items()}
    settings = settings_for(solver, n_steps, dt)
    lie = getattr(model, "rotation_nodes", "") == "lie-group"
    if lie:
        # converged when the residual per coordinate is below rtol × the nominal mesh force (Exudyn:
        # ‖r‖ / n ≤ absoluteTolerance), or by the relative rule; on Lie-group nodes the first residual of a step
        # is small (the rotation predictor is exact for a steady spin), so this rule decides most steps
        settings.timeIntegration.newton.absoluteTolerance = solver.newton_rtol * model.info["force_scale_n"]
    run = run_with_progress(mbs, settings, n_steps, dt, quiet)
    status, message, solver_output = run["status"], run["message"], run["solver_output"]
    wall, cpu = run["wall_s"], run["cpu_s"]
    newton_its, jacobians = run["newton_iterations"], run["jacobians"]

    data = {}
    for key, (sq, sqt) in node_sensors.items():
        q = np.asarray(mbs.GetSensorStoredData(sq))
        qt = np.asarray(mbs.GetSensorStoredData(sqt))
        data[key] = (q, qt)
    bearing_data = {name: np.asarray(mbs.GetSensorStoredData(sb)) for name, sb in bearing_sensors.items()}
    n = min([len(v[0]) for v in data.values()] + [len(v) for v in bearing_data.values()])
    t = next(iter(data.values()))[0][:n, 0]
    nodes = {k: (v[0][:n, 1:], v[1][:n, 1:]) for k, v in data.items()}
    if lie:         # as Euler-parameter coordinates, which the force laws and channels read
        nodes = {k: euler_parameter_coordinates(q, qt, continuous=True)[:2] for k, (q, qt) in nodes.items()}
    bearings = {name: v[:n, 1:4] for name, v in bearing_data.items()}
    t_reached = float(t[-1]) if n else 0.0
    if status == "ok" and t_reached < n_steps * dt - 0.5 * dt:
        status, message = "failed", "time integration stopped early"
    if status == "failed":
        message = f"{message} (time reached {t_reached:.6g} s of {n_steps * dt:.6g} s)"
    return dict(time=t, nodes=nodes, bearing_force=bearings, status=status, message=message, t_reached=t_reached,
                solver_output=solver_output[-2000:],
                stats=dict(steps=int(max(n - 1, 0)), newton_iterations=newton_its, jacobians=jacobians, wall_s=wall, cpu_s=cpu, dt=dt,
                           ms_per_step=1e3 * wall / max(n - 1, 1), cpu_ms_per_step=1e3 * cpu / max(n - 1, 1)))
