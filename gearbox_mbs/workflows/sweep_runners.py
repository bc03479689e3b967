"""Case runners for :mod:`gearbox_mbs.workflows.sweep`: the scenario adapter for gearbox studies, and a fast reference.

A runner is ``f(params: dict, seed: int[, workdir=Path][, sweep_dir=Path]) -> dict`` of scalar metrics.

- :func:`run_scenario_case` (the default) imports the scenario script named in ``params["scenario"]``, calls its
  entry point with the other parameters as overrides (or, for a ``gearbox(level)`` + ``scenario(level)``
  script, builds the deviations and runs the Exudyn :class:`~gearbox_mbs.simulation.Simulation` itself), and
  turns the results file (docs/architecture.md contract) into the sweep metrics of :func:`gearbox_mbs.post.metrics.run_metrics`.
- :func:`oscillator_case` is a pure-numpy damped single-DOF oscillator under harmonic force, integrated in
  time (RK4); its steady amplitude has a closed form, which makes it the loopback runner of the sweep tests
  and a smoke test of a sweep set-up without Exudyn.
"""

from __future__ import annotations

import inspect
import json
import math
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog.gearboxes import seed002_deviations as seed_devs
from gearbox_mbs.catalog import call_script, import_file_module, is_path, load_scenario, SCENARIO_DIR, scenario_names
from gearbox_mbs.errors import check_choice, check_real, ParameterError
from gearbox_mbs.fem.housing import ELEMENTS
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.io import load_npz
from gearbox_mbs.post.metrics import run_metrics
from gearbox_mbs.post.results import Results
from gearbox_mbs.post.signal import phase_at
from gearbox_mbs.simulation import FORMULATIONS, HOUSINGS, Simulation

#: the scenario entry points the adapter looks for, in this order
ENTRY_POINTS = ("run_case", "run")
#: keyword options of the ``[metrics]`` table of a sweep file
METRIC_OPTIONS = ("mesh_frequency_hz", "t_steady_s", "pair", "sensor")
# ------------------------------------------------------------------------------------------ spectral line
def amplitude_at(x, t, f_hz: float) -> float:
    """Amplitude of the line at ``f_hz`` in the uniformly sampled signal ``x(t)`` (Hann window, DFT at f).

    The mean is removed, a Hann window applied and the discrete-time Fourier transform evaluated exactly at
    ``f_hz`` (no bin rounding), divided by the window's coherent gain: ``A`` for ``A cos(2π f t + φ)``; the
    negative-frequency image is removed to first order. Lines closer than ~2/T (T = record length) leak into
    each other. This is :func:`gearbox_mbs.post.signal.phase_at` on a time grid.

    Parameters
    ----------
    x : array_like
        Signal [any unit].
    t : array_like
        Uniform time grid [s], same length as ``x``.
    f_hz : float
        Frequency [Hz], in (0, fs/2]; the record should span several periods.

    Returns
    -------
    float
        Amplitude [unit of x].
    """
    f_hz = check_real("f_hz", f_hz, 0.0, lo_open=True, unit="Hz")
    x = np.asarray(x, float)
    t = np.asarray(t, float)
    if x.shape != t.shape or x.ndim != 1 or x.size < 8:
        raise ValueError(f"amplitude_at needs 1-D x and t of equal length >= 8, got {x.shape} and {t.shape}")
    dt = np.diff(t)
    if dt.min() <= 0 or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("amplitude_at needs a uniform, increasing time grid")

    return phase_at(x, 1.0 / dt.mean(), f_hz)[0]


# ------------------------------------------------------------------------------------------ test runner
def oscillator_case(params: dict, seed: int) -> dict:
    """Damped oscillator ``m x'' + c x' + k x = F cos(Ω t)``, integrated (RK4) to steady state.

    Parameters (``params`` keys; all optional except ``f_n_hz`` and ``f_drive_hz``)
    ------------------------------------------------------------------------------
    f_n_hz : natural frequency [Hz]; f_drive_hz : drive frequency [Hz]; zeta : damping ratio [-] (0.05);
    force_n : force amplitude [N] (1); mass_kg : mass [kg] (1); noise_m : std of additive measurement noise
    drawn from ``default_rng(seed)`` [m] (0); steps_per_period : RK4 steps per drive period [-] (64).

    Returns
    -------
    dict
        ``amplitude_m`` (Hann-DFT amplitude at the drive frequency over the last 10 drive periods),
        ``amplitude_analytic_m`` = (F/k) / sqrt((1 - r²)² + (2ζr)²) with r = Ω/ω_n, ``x_pp_m`` (peak-to-peak of
        the measured window) and ``noise_first_m`` (the first noise sample; tells which seed was used).
    """
    f_n = check_real("f_n_hz", params.get("f_n_hz"), 0.0, lo_open=True, unit="Hz")
    f_d = check_real("f_drive_hz", params.get("f_drive_hz"), 0.0, lo_open=True, unit="Hz")
    zeta = check_real("zeta", params.get("zeta", 0.05), 0.0, 10.0, lo_open=True)
    F = check_real("force_n", params.get("force_n", 1.0), unit="N")
    m = check_real("mass_kg", params.get("mass_kg", 1.0), 0.0, lo_open=True, unit="kg")
    noise = check_real("noise_m", params.get("noise_m", 0.0), 0.0, unit="m")
    spp = int(check_real("steps_per_period", params.get("steps_per_period", 64), 16, 4096))
    wn, W = 2 * np.pi * f_n, 2 * np.pi * f_d
    k, c = m * wn**2, 2 * zeta * m * wn
    dt = 1.0 / (f_d * spp)
    # the transient decays as exp(-ζ ω_n t): run 12 decay times (e^-12 ≈ 6e-6 left) plus 10 measured periods
    n_meas = 10 * spp
    n_trans = int(math.ceil(12.0 / (zeta * wn) / dt))
    n = n_trans + n_meas

    def acc(t, x, v):
        return (F * math.cos(W * t) - c * v - k * x) / m

    x = v = 0.0
    xs = np.empty(n_meas)
    for i in range(n):
        t = i * dt
        if i >= n_trans:
            xs[i - n_trans] = x
        k1x, k1v = v, acc(t, x, v)
        k2x, k2v = v + 0.5 * dt * k1v, acc(t + 0.5 * dt, x + 0.5 * dt * k1x, v + 0.5 * dt * k1v)
        k3x, k3v = v + 0.5 * dt * k2v, acc(t + 0.5 * dt, x + 0.5 * dt * k2x, v + 0.5 * dt * k2v)
        k4x, k4v = v + dt * k3v, acc(t + dt, x + dt * k3x, v + dt * k3v)
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    e = np.random.default_rng(seed).standard_normal(n_meas) * noise
    xs = xs + e
    tm = (n_trans + np.arange(n_meas)) * dt
    r = f_d / f_n
    return {"amplitude_m": amplitude_at(xs, tm, f_d),
            "amplitude_analytic_m": (F / k) / math.sqrt((1 - r * r) ** 2 + (2 * zeta * r) ** 2),
            "x_pp_m": float(np.ptp(xs)), "noise_first_m": float(e[0])}


# ----------------------------------------------------------------------------------- scenario adapter
def _resolve_scenario(scenario: str, sweep_dir: Path | None) -> Path:
    if not is_path(scenario) and scenario in scenario_names():
        return SCENARIO_DIR / f"{scenario}.py"
    p = Path(scenario)
    if p.is_absolute():
        cands = [p]
    else:
        base = (sweep_dir or Path.cwd()).resolve()
        cands = [d / p for d in (base, *base.parents)] + [Path.cwd() / p]
    for c in cands:
        if c.is_file():
            return c
    raise FileNotFoundError(2, "scenario script not found (neither a bundled scenario name nor a file beside "
                               "the sweep file, in its parent folders or in the current directory)", scenario)


def _import_scenario(path: Path):

    if path.parent == SCENARIO_DIR:   # a bundled scenario: the package module itself
        return load_scenario(path.stem)
    return import_file_module(path, "_gearbox_scenario_" + "".join(ch if ch.isalnum() else "_"
                                                                    for ch in str(path.resolve()))[-80:])


def _call(fn, overrides: dict, extra: dict):
    """Call ``fn`` with the keyword arguments its signature accepts; ``overrides`` as dict or as keywords."""
    sig = inspect.signature(fn).parameters
    var_kw = any(p.kind is p.VAR_KEYWORD for p in sig.values())
    kw = {k: v for k, v in extra.items() if k in sig or var_kw}
    if "params" in sig:
        return fn(params=overrides, **kw)
    if "overrides" in sig:
        return fn(overrides=overrides, **kw)
    bad = [k for k in overrides if k not in sig and not var_kw]
    if bad:
        raise ValueError(f"scenario entry point {fn.__name__}() does not accept the swept parameters {bad}")
    return fn(**overrides, **kw)


def _results_of(ret, out_path: Path) -> tuple[dict, dict]:
    """Turn what a scenario entry point returned into (arrays, metadata)."""
    if ret is None or isinstance(ret, (str, Path)):
        return load_npz(ret if ret is not None else out_path)
    if isinstance(ret, tuple) and len(ret) == 2 and isinstance(ret[0], dict):
        return ret[0], ret[1] or {}
    if isinstance(ret, dict) and "time" in ret:
        meta = ret.get("metadata", {})
        meta = json.loads(meta) if isinstance(meta, str) else meta
        return {k: v for k, v in ret.items() if k != "metadata"}, meta
    for saver in ("save", "to_npz", "save_npz"):
        if callable(getattr(ret, saver, None)):
            getattr(ret, saver)(out_path)
            return load_npz(out_path)
    raise TypeError(f"scenario returned {type(ret).__name__}: expected a results path, a results object with "
                    ".save(path), or a dict of arrays with 'time'")


#: parameters the adapter itself understands for a ``gearbox(level)`` + ``scenario(level)`` script
STANDARD_KEYS = ("level", "housing", "housing_element", "formulation", "t_end_s", "mesh", "tilt_deg", "tilt_gear", "tilt_half",
                 "tilt_plane", "tilt_rotating", "eccentricity_m", "eccentric_gear", "eccentric_half",
                 "eccentricity_phase_deg", "crowning_m", "crowning_gear")


def standard_deviations(p: dict, defaults: dict | None = None) -> tuple:
    """``HalfDeviation`` objects from the sweep's deviation parameters (popped from ``p``).

    Built by the one definition of the study deviations (:func:`gearbox_mbs.catalog.gearboxes.seed002_deviations.tilt_deviation`,
    :func:`~gearbox_mbs.catalog.gearboxes.seed002_deviations.eccentricity_deviation`, :func:`~gearbox_mbs.catalog.gearboxes.seed002_deviations.crowning_deviations`):
    ``tilt_deg`` [°] on (``tilt_gear``, ``tilt_half``), in the plane of action (``tilt_plane`` = "in", or
    "out"), turning with the gear (``tilt_rotating`` = true) or fixed in space; ``eccentricity_m`` [m] on
    (``eccentric_gear``, ``eccentric_half``) at ``eccentricity_phase_deg`` [°]; ``crowning_m`` [m] lead
    crowning on both halves of ``crowning_gear`` (acts on both flanks). Zero values give no deviation.
    Parameters not given take ``defaults`` (default :data:`gearbox_mbs.catalog.gearboxes.seed002_deviations.SEED_DEVIATIONS`).
    """
    d = dict(seed_devs.SEED_DEVIATIONS if defaults is None else defaults)
    devs = []
    tilt = check_real("tilt_deg", p.pop("tilt_deg", 0.0), -5.0, 5.0, unit="deg")
    gear, half = p.pop("tilt_gear", d["tilt_gear"]), p.pop("tilt_half", d["tilt_half"])
    plane = p.pop("tilt_plane", d["tilt_plane"])
    rotating = p.pop("tilt_rotating", d["tilt_rotating"])
    if plane not in ("in", "out"):
        raise ValueError(f"tilt_plane = {plane!r} is invalid: must be 'in' or 'out'")
    if not isinstance(rotating, bool):
        raise ValueError(f"tilt_rotating = {rotating!r} is invalid: must be true or false")
    if tilt:
        devs.append(seed_devs.tilt_deviation(tilt, gear=gear, half=half, plane=plane, rotating=rotating))
    ecc = check_real("eccentricity_m", p.pop("eccentricity_m", 0.0), 0.0, 0.01, unit="m")
    gear, half = p.pop("eccentric_gear", d["eccentric_gear"]), p.pop("eccentric_half", d["eccentric_half"])
    phase = check_real("eccentricity_phase_deg", p.pop("eccentricity_phase_deg", d["eccentricity_phase_deg"]),
                       unit="deg")
    if ecc:
        devs.append(seed_devs.eccentricity_deviation(ecc, gear=gear, half=half, phase_deg=phase))
    crown = check_real("crowning_m", p.pop("crowning_m", 0.0), -0.01, 0.01, unit="m")
    gear = p.pop("crowning_gear", d["crowning_gear"])
    if crown:
        devs += list(seed_devs.crowning_deviations(crown, gear=gear))
    return tuple(devs)


def _run_standard(mod, p: dict, seed: int, out_path: Path):
    """Run a script defining ``gearbox(level)`` and ``scenario(level)`` on :class:`~gearbox_mbs.simulation.Simulation`."""
    import dataclasses

    level = p.pop("level", "full")
    housing = p.pop("housing", "rigid")
    housing_element = p.pop("housing_element", None)     # None: the level's default (tet10)
    formulation = p.pop("formulation", "linear")
    t_end = p.pop("t_end_s", None)
    gb = mod.gearbox(level)
    sc = mod.scenario(level)
    mesh = p.pop("mesh", gb.meshes[0].name)
    if mesh not in [m.name for m in gb.meshes]:
        raise ValueError(f"mesh = {mesh!r} is invalid: must be one of {[m.name for m in gb.meshes]}")
    devs = standard_deviations(p)   # default: seed_devs.SEED_DEVIATIONS, the scenario scripts' definition
    fields = {f.name for f in dataclasses.fields(sc)} - {"deviations", "solver", "name"}
    bad = sorted(set(p) - fields)
    if bad:
        raise ValueError(f"parameters {bad} are neither Scenario fields {sorted(fields)} nor sweep deviation "
                         f"parameters {list(STANDARD_KEYS)}")
    merged = {k: tuple(v) for k, v in dict(sc.deviations).items()}
    merged[mesh] = merged.get(mesh, ()) + devs
    sc = sc.with_(deviations=merged, seed=int(seed) % 2**63, **p)
    res = Simulation(gb, sc, housing=housing, quiet=True, t_end=t_end, housing_element=housing_element,
                     formulation=formulation).run()
    res.save(out_path)
    return out_path


def run_scenario_case(params: dict, seed: int, workdir: Path | None = None, sweep_dir: Path | None = None) -> dict:
    """Run one scenario case and return its :func:`gearbox_mbs.post.metrics.run_metrics` (the default gearbox sweep runner).

    Parameters
    ----------
    params : dict
        ``scenario`` (a bundled scenario name, or a script path resolved beside the sweep file, then upwards, then in the current
        directory), optional ``metrics`` (keyword options of :func:`gearbox_mbs.post.metrics.run_metrics`: ``mesh_frequency_hz``, ``t_steady_s``, ``pair``, ``sensor``), everything else passed to the
        scenario as overrides (e.g. ``tilt_deg``, ``eccentricity_m``, ``crowning_m``, ``housing``).
    seed : int
        Seed handed to the scenario (``seed=``) when its entry point accepts one [-].
    workdir : Path, optional
        Folder for this case's results file ``results.npz``.
    sweep_dir : Path, optional
        Folder of the sweep file.

    The scenario module defines either

    - ``run_case`` or ``run`` (checked in that order) accepting the overrides (as ``params=`` / ``overrides=``
      dict or as keywords) and optionally ``seed``, ``out`` (results path) and ``quiet``, returning the results
      path, a results object with ``.save(path)``, a dict of arrays or ``None`` (then ``out`` is read); or
    - ``gearbox(level)`` and ``scenario(level)`` (the pattern of the bundled scenarios, :mod:`gearbox_mbs.catalog.scenarios`): the adapter then
      pops ``level`` ("full"), ``housing`` ("rigid"), ``housing_element`` (None: the level's default, tet10),
      ``formulation`` ("linear"),
      ``t_end_s``, ``mesh`` (first mesh) and the deviation
      parameters of :func:`standard_deviations` (defaults: :data:`gearbox_mbs.catalog.gearboxes.seed002_deviations.SEED_DEVIATIONS`, the
      scenario scripts' definition — output gear, half L, tilt turning with the gear), adds those
      deviations to the scenario's own, applies the
      remaining parameters as :class:`~gearbox_mbs.inputs.scenario.Scenario` fields (``speed_rpm``, ``torque``, …),
      and runs :class:`~gearbox_mbs.simulation.Simulation` (the results file goes to ``workdir``).
    """
    p = dict(params)
    scenario = p.pop("scenario", None)
    if not scenario:
        raise ValueError('run_scenario_case needs params["scenario"] (the sweep\'s scenario = "...")')
    options = p.pop("metrics", {})
    mod = _import_scenario(_resolve_scenario(scenario, sweep_dir))
    fn = next((getattr(mod, n) for n in ENTRY_POINTS if callable(getattr(mod, n, None))), None)
    standard = all(callable(getattr(mod, n, None)) for n in ("gearbox", "scenario"))
    if fn is None and not standard:
        raise NotImplementedError(f"scenario {scenario} defines neither {' nor '.join(ENTRY_POINTS)}() nor "
                                  "gearbox(level) + scenario(level)")
    workdir = Path(workdir) if workdir is not None else Path.cwd()
    workdir.mkdir(parents=True, exist_ok=True)
    out_path = workdir / "results.npz"
    if fn is not None:
        ret = _call(fn, p, {"seed": seed, "out": out_path, "quiet": True})
    else:
        ret = _run_standard(mod, p, seed, out_path)
    arrays, meta = _results_of(ret, out_path)
    status = meta.get("status", "ok") if isinstance(meta, dict) else "ok"
    if isinstance(status, str) and status.lower() not in ("ok", "success", "finished", "done"):
        raise RuntimeError(f"scenario run ended with status {status!r}")
    unknown = set(options) - set(METRIC_OPTIONS)
    if unknown:
        raise ParameterError("metrics", sorted(unknown), f"unknown options; valid: {', '.join(METRIC_OPTIONS)}")
    if "time" not in arrays:
        raise ValueError("results have no 'time' array")
    t = np.asarray(arrays.pop("time"), float)
    return run_metrics(Results(time=t, channels=arrays, metadata=dict(meta or {})), **options)


def _precheck_scenario(params: dict, sweep_dir: Path | None) -> None:
    """Before a sweep starts (called for every case): the scenario script exists, loads
    (:class:`~gearbox_mbs.errors.ScriptError` with ``file:line`` otherwise) and defines an entry point; for a
    ``gearbox(level)`` + ``scenario(level)`` script, every parameter is one the adapter or the Scenario knows
    and the adapter's choices (housing, formulation, housing_element, tilt_plane, mesh) are valid ones."""
    import dataclasses

    scenario = params.get("scenario")
    if not scenario:
        raise ValueError('the sweep needs scenario = "NAME" (bundled) or "FILE.py" for run_scenario_case')
    mod = _import_scenario(_resolve_scenario(scenario, sweep_dir))
    fn = next((getattr(mod, n) for n in ENTRY_POINTS if callable(getattr(mod, n, None))), None)
    standard = all(callable(getattr(mod, n, None)) for n in ("gearbox", "scenario"))
    if fn is None and not standard:
        raise ValueError(f"scenario {scenario} defines no {' or '.join(ENTRY_POINTS)}() and not gearbox(level) + "
                         "scenario(level): the sweep adapter needs one of them")
    unknown_metrics = set(params.get("metrics") or {}) - {"mesh_frequency_hz", "t_steady_s", "pair", "sensor"}
    if unknown_metrics:
        raise ParameterError("metrics", sorted(unknown_metrics), "unknown options; valid: mesh_frequency_hz, "
                             "t_steady_s, pair, sensor")
    if fn is not None:
        return
    fields = {f.name for f in dataclasses.fields(Scenario)} - {"deviations", "solver", "name"}
    known = set(STANDARD_KEYS) | fields | {"scenario", "metrics"}
    bad = sorted(set(params) - known)
    if bad:
        raise ParameterError("parameters", bad, f"unknown to the scenario adapter: valid are its own "
                             f"{list(STANDARD_KEYS)} and the Scenario fields {sorted(fields)}")
    check_choice("housing", params.get("housing", "rigid"), HOUSINGS)
    check_choice("formulation", params.get("formulation", "linear"), FORMULATIONS)
    if params.get("housing_element") is not None:
        check_choice("housing_element", params["housing_element"], ELEMENTS)
    check_choice("tilt_plane", params.get("tilt_plane", "in"), ("in", "out"))
    level = params.get("level", "full")
    call_script(mod, mod.scenario, level)      # the level is one the script knows
    gb = call_script(mod, mod.gearbox, level)
    names = [m.name for m in gb.meshes]
    check_choice("mesh", params.get("mesh", names[0]), names)


run_scenario_case.precheck = _precheck_scenario
