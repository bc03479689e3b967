"""Parameter sweeps: definition, stable case ids, seeded draws, resumable execution, summary table and plots.

A *sweep* is a base parameter dict plus parameters to vary, given in a TOML file (or a Python script
defining ``SWEEP``, a dict of the same shape) beside the scenarios::

    name = "tilt_sweep"
    runner = "gearbox_mbs.workflows.sweep_runners:run_scenario_case"   # importable "package.module:function"
    scenario = "baseline"          # a bundled scenario, or a script path; params["scenario"] of the runner
    seed = 20261212                                          # root of every random stream

    [base]                       # the same in every case
    tilt_half = "L"
    [grid]                       # cartesian product; a list or {start, stop, num}
    tilt_deg = { start = 0.0, stop = 0.03, num = 7 }
    [list]                       # zipped: equal-length lists, one case per index
    speed_rpm = [300.0, 236.0]
    [random]                     # n independent draws
    n = 200
    eccentricity_m = { dist = "uniform", low = 0.0, high = 2.0e-4 }
    [metrics]                    # options of the runner's metric extraction → params["metrics"]
    pair = "pinion-gear"

Cases are the product (grid points) × (list entries) × (random draws). Draw ``i`` takes its values from
child ``i`` of ``numpy.random.SeedSequence(seed).spawn(n)`` (parameters in sorted name order), so a draw does
not depend on ``n`` nor on the other draws, and the grid/list combinations share the same draws (common
random numbers: a paired comparison, e.g. with vs without crowning). Every case also gets its own runner seed,
spawned from its draw's stream.

A runner is ``f(params: dict, seed: int[, workdir=Path][, sweep_dir=Path]) -> dict`` of scalar metrics; it
raises on failure. Each case's id is the first 16 hex digits of the SHA-256 of the canonical JSON of its
parameters (sorted keys), so it does not depend on the order the parameters were written in.

Execution (:func:`run_sweep`) runs the cases on a local spawn-context process pool or on Dask distributed,
writes each case's record atomically to ``OUT/cases/<id>.json`` as it arrives, records a failing case with
its error and goes on, rebuilds the pool when a worker process dies (cases that were running then are retried
one at a time so that the culprit is found; a case that kills its worker ``max_attempts`` times is recorded as
``crashed``), and skips finished cases when re-run. :func:`summary_rows` / :func:`write_summary` give the CSV; random
sweeps also get ``OUT/distribution.csv`` (:func:`distribution_rows`: mean, std, quantiles per group).
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import itertools
import json
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from gearbox_mbs.catalog import call_script, import_file_module
from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real, ParameterError
from gearbox_mbs.io import (check_writable_folder, FolderLock, remove_stale_temporaries, save_csv_atomic,
                            save_figure_atomic, save_json_atomic)

DEFAULT_RUNNER = "gearbox_mbs.workflows.sweep_runners:run_scenario_case"
STATUSES = ("ok", "failed", "crashed")
_RESERVED = ("case_id", "status", "draw", "error")
_DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "loguniform": ("low", "high"),
                  "choice": ("values",)}
_TOP_KEYS = {"name", "description", "runner", "scenario", "seed", "base", "grid", "list", "random", "metrics"}


# --------------------------------------------------------------------------------------------- definition
def canonical_json(obj) -> str:
    """Canonical JSON text of ``obj``: sorted keys, no spaces, numpy scalars as Python numbers, no NaN."""
    return json.dumps(_plain(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(params: dict) -> str:
    """Stable id of a case: first 16 hex digits of SHA-256 of ``canonical_json(params)``."""
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()[:16]


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_plain(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _check_finite(field: str, value) -> None:
    """Refuse NaN and ±inf anywhere in a parameter value (they have no canonical JSON, hence no case id)."""
    v = _plain(value)
    if isinstance(v, float) and not math.isfinite(v):
        raise ParameterError(field, v, "must be a finite number")
    if isinstance(v, (list, tuple)):
        for x in v:
            _check_finite(field, x)
    elif isinstance(v, dict):
        for k, x in v.items():
            _check_finite(f"{field}.{k}", x)


def _nice(v: float) -> float:
    """Round a computed grid value to 12 significant digits (0.015000000000000001 → 0.015)."""
    return float(f"{v:.12g}")


def _grid_values(name: str, spec) -> list:
    if isinstance(spec, list):
        if not spec:
            raise ParameterError(f"grid.{name}", spec, "must be a non-empty list or {start, stop, num}")
        return [_plain(v) for v in spec]
    if isinstance(spec, dict):
        unknown = set(spec) - {"start", "stop", "num", "step"}
        if unknown or "start" not in spec or "stop" not in spec or ("num" in spec) == ("step" in spec):
            raise ParameterError(f"grid.{name}", spec, "must be {start, stop, num} or {start, stop, step}")
        a = check_real(f"grid.{name}.start", spec["start"])
        b = check_real(f"grid.{name}.stop", spec["stop"])
        if "num" in spec:
            n = check_int(f"grid.{name}.num", spec["num"], 1, 10**6)
            return [_nice(a)] if n == 1 else [_nice(a + k * (b - a) / (n - 1)) for k in range(n)]
        h = check_real(f"grid.{name}.step", spec["step"], 0.0, lo_open=True)
        n = int(math.floor((b - a) / h + 1e-9)) + 1
        if n < 1:
            raise ParameterError(f"grid.{name}", spec, "needs stop >= start")
        return [_nice(a + k * h) for k in range(n)]
    raise ParameterError(f"grid.{name}", spec, "must be a non-empty list or {start, stop, num}")


def _check_random_spec(name: str, spec) -> dict:
    if not isinstance(spec, dict) or "dist" not in spec:
        raise ParameterError(f"random.{name}", spec, f"must be a table with dist in {sorted(_DISTRIBUTIONS)}")
    dist = check_choice(f"random.{name}.dist", spec["dist"], _DISTRIBUTIONS)
    need = set(_DISTRIBUTIONS[dist])
    if set(spec) - {"dist"} != need:
        raise ParameterError(f"random.{name}", spec, f"dist = {dist!r} needs exactly the keys {sorted(need)}")
    if dist == "choice":
        if not isinstance(spec["values"], list) or not spec["values"]:
            raise ParameterError(f"random.{name}.values", spec["values"], "must be a non-empty list")
    elif dist == "normal":
        check_real(f"random.{name}.mean", spec["mean"])
        check_real(f"random.{name}.std", spec["std"], 0.0)
    else:
        lo = check_real(f"random.{name}.low", spec["low"], 0.0 if dist == "loguniform" else None,
                        lo_open=dist == "loguniform")
        check_real(f"random.{name}.high", spec["high"], lo)
    return dict(spec)


def _draw(rng: np.random.Generator, spec: dict):
    dist = spec["dist"]
    if dist == "uniform":
        return float(rng.uniform(spec["low"], spec["high"]))
    if dist == "normal":
        return float(rng.normal(spec["mean"], spec["std"]))
    if dist == "loguniform":
        return float(math.exp(rng.uniform(math.log(spec["low"]), math.log(spec["high"]))))
    return _plain(spec["values"][int(rng.integers(len(spec["values"])))])


@dataclass(frozen=True)
class Case:
    """One case of a sweep.

    Attributes
    ----------
    id : str
        Stable id (:func:`case_id` of ``params``).
    params : dict
        Full parameter dict handed to the runner (base + varied values + ``scenario``/``metrics``).
    varied : dict
        The varied values only (grid, list and random parameters) — the columns of the summary table.
    seed : int
        Runner seed of this case (from its draw's ``SeedSequence`` stream) [-].
    draw : int
        Index of the random draw (0 when the sweep has no random part).
    """

    id: str
    params: dict
    varied: dict
    seed: int
    draw: int = 0


@dataclass(frozen=True)
class Sweep:
    """A validated sweep definition (see the module docstring for the file format).

    Attributes
    ----------
    name : str
        Name (default output folder ``out/sweeps/<name>``).
    runner : str
        ``"package.module:function"`` run for each case.
    base, grid, lists, random, metrics : dict
        As in the file; ``lists`` is the ``[list]`` table, ``random`` holds the distributions.
    n_random : int
        Number of random draws (0: no random part).
    seed : int
        Root seed of the draws and runner seeds [-].
    scenario : str or None
        Scenario script as written in the file (relative paths are resolved by the runner).
    source : Path or None
        The file it was read from; its folder is handed to runners as ``sweep_dir``.
    """

    name: str
    runner: str = DEFAULT_RUNNER
    base: dict = field(default_factory=dict)
    grid: dict = field(default_factory=dict)
    lists: dict = field(default_factory=dict)
    random: dict = field(default_factory=dict)
    n_random: int = 0
    seed: int = 0
    scenario: str | None = None
    metrics: dict = field(default_factory=dict)
    description: str = ""
    source: Path | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip() or self.name.strip() in (".", "..") \
                or any(c in self.name for c in "/\\"):
            raise ParameterError("name", self.name, "must be a non-empty string without slashes (it names the "
                                 "default output folder out/sweeps/NAME)")
        if not isinstance(self.runner, str) or self.runner.count(":") != 1:
            raise ParameterError("runner", self.runner, 'must be "package.module:function"')
        check_int("seed", self.seed, 0)
        check_int("random.n", self.n_random, 0, 10**7)
        if bool(self.random) != (self.n_random > 0):
            raise ParameterError("random.n", self.n_random, "must be >= 1 exactly when random parameters are given")
        object.__setattr__(self, "grid", {k: _grid_values(k, v) for k, v in self.grid.items()})
        object.__setattr__(self, "random", {k: _check_random_spec(k, v) for k, v in self.random.items()})
        lens = {k: len(v) if isinstance(v, list) else -1 for k, v in self.lists.items()}
        if any(n < 1 for n in lens.values()) or len(set(lens.values())) > 1:
            raise ParameterError("list", lens, "must hold non-empty lists of one common length")
        names = [*self.grid, *self.lists, *self.random]
        dup = {n for n in names if names.count(n) > 1} | (set(names) & set(self.base))
        if dup:
            raise ParameterError("parameters", sorted(dup), "each parameter may appear in only one of "
                                 "base/grid/list/random")
        if {"scenario", "metrics"} & set(names) | {"scenario", "metrics"} & set(self.base):
            raise ParameterError("parameters", sorted(names), '"scenario" and "metrics" are top-level keys')
        for part, table in (("base", self.base), ("grid", self.grid), ("list", self.lists),
                            ("metrics", self.metrics)):
            for k, v in table.items():
                _check_finite(f"{part}.{k}", v)
        for k, spec in self.random.items():
            _check_finite(f"random.{k}", spec.get("values", []))

    @property
    def varied_names(self) -> list[str]:
        """Names of the varied parameters, in grid, list, random order."""
        return [*self.grid, *self.lists, *self.random]

    @property
    def sweep_dir(self) -> Path:
        """Folder of the sweep file (the current directory when built in memory)."""
        return self.source.parent if self.source is not None else Path.cwd()

    def cases(self) -> list[Case]:
        """All cases, in the order (draw, grid point, list entry) with the grid's last name varying fastest."""
        combos = []
        n_list = len(next(iter(self.lists.values()))) if self.lists else 1
        for point in itertools.product(*self.grid.values()):
            for j in range(n_list):
                c = dict(zip(self.grid, point))
                c.update({k: _plain(v[j]) for k, v in self.lists.items()})
                combos.append(c)
        n_draws = max(self.n_random, 1)
        streams = np.random.SeedSequence(self.seed).spawn(n_draws)
        out, seen = [], {}
        for i, ss in enumerate(streams):
            draw_ss, runner_ss = ss.spawn(2)
            rng = np.random.default_rng(draw_ss)
            drawn = {k: _draw(rng, self.random[k]) for k in sorted(self.random)}
            seeds = [int(s.generate_state(1, np.uint64)[0]) for s in runner_ss.spawn(len(combos))]
            for c, s in zip(combos, seeds):
                varied = {**c, **{k: drawn[k] for k in self.random}}
                params = {**_plain(self.base), **varied}
                if self.scenario is not None:
                    params["scenario"] = self.scenario
                if self.metrics:
                    params["metrics"] = _plain(self.metrics)
                cid = case_id(params)
                if cid in seen:
                    raise ParameterError("cases", varied, f"duplicates case {seen[cid]} (same parameters)")
                seen[cid] = varied
                out.append(Case(cid, params, varied, s, i))
        return out


def sweep_from_dict(d: dict, source: str | os.PathLike | None = None) -> Sweep:
    """Build a :class:`Sweep` from the parsed file contents ``d`` (see the module docstring)."""
    if not isinstance(d, dict):
        raise ParameterError("sweep", type(d).__name__, "must be a table/dict")
    unknown = set(d) - _TOP_KEYS
    if unknown:
        raise ParameterError("sweep", sorted(unknown), f"unknown top-level keys; valid: {sorted(_TOP_KEYS)}")
    random = dict(d.get("random", {}))
    n = random.pop("n", 0)
    src = Path(source).resolve() if source is not None else None
    return Sweep(name=d.get("name", src.stem if src else ""), runner=d.get("runner", DEFAULT_RUNNER),
                 base=dict(d.get("base", {})), grid=dict(d.get("grid", {})), lists=dict(d.get("list", {})),
                 random=random, n_random=n, seed=d.get("seed", 0), scenario=d.get("scenario"),
                 metrics=dict(d.get("metrics", {})), description=d.get("description", ""), source=src)


def load_sweep(path: str | os.PathLike) -> Sweep:
    """Read a sweep from a ``.toml`` file or from a ``.py`` script defining ``SWEEP`` (a dict) or ``sweep()``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "sweep file not found", str(path))
    if path.suffix == ".toml":
        try:
            import tomllib
        except ImportError:  # Python 3.10
            try:
                import tomli as tomllib
            except ImportError:
                raise ValueError("TOML sweeps need Python >= 3.11 (tomllib) or the tomli package; "
                                 "or write the sweep as a .py defining SWEEP") from None
        try:
            d = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"{path}: invalid TOML: {err}") from None
    elif path.suffix == ".py":
        mod = _import_path(path)
        if hasattr(mod, "SWEEP"):
            d = mod.SWEEP
        elif callable(getattr(mod, "sweep", None)):
            d = call_script(mod, mod.sweep)
        else:
            raise ValueError(f"{path}: a Python sweep must define SWEEP (dict) or sweep() -> dict")
    else:
        raise ValueError(f"{path}: a sweep file must be .toml or .py")
    return sweep_from_dict(d, source=path)


def _import_path(path: Path):
    return import_file_module(path, f"_gearbox_sweep_{hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:10]}")


def resolve_runner(spec: str) -> Callable:
    """Import ``"package.module:function"`` and return the function."""
    mod_name, _, fn_name = spec.partition(":")
    try:
        fn = getattr(importlib.import_module(mod_name), fn_name)
    except (ImportError, AttributeError) as err:
        raise ValueError(f"runner {spec!r} cannot be imported: {err}") from None
    if not callable(fn):
        raise ValueError(f"runner {spec!r} is not callable")
    return fn


# ------------------------------------------------------------------------------------------------- worker
def execute_case(runner: str, params: dict, seed: int, case: str, workdir: str | None, sweep_dir: str | None,
                 marker_dir: str | None = None) -> dict:
    """Run one case in a worker; never raises for a runner error (the record says ``failed``).

    Parameters
    ----------
    runner : str
        ``"package.module:function"``.
    params : dict
        Case parameters.
    seed : int
        Runner seed [-].
    case : str
        Case id (for the start marker).
    workdir, sweep_dir : str or None
        Handed to the runner when its signature accepts ``workdir`` / ``sweep_dir``.
    marker_dir : str or None
        Where to write a start marker ``<id>.start`` (local pool: tells which cases were running when a worker
        process died).

    Returns
    -------
    dict
        ``status`` ("ok" or "failed"), ``metrics``, ``error``, ``traceback``, ``wall_s`` [s], ``pid``.
    """
    marker = Path(marker_dir) / f"{case}.start" if marker_dir else None
    if marker is not None:
        marker.write_text(str(os.getpid()))
    t0 = time.perf_counter()
    rec = {"status": "ok", "metrics": {}, "error": "", "traceback": "", "pid": os.getpid()}
    try:
        fn = resolve_runner(runner)
        kwargs = {}
        sig = inspect.signature(fn).parameters
        has_var = any(p.kind is p.VAR_KEYWORD for p in sig.values())
        if workdir is not None and ("workdir" in sig or has_var):
            Path(workdir).mkdir(parents=True, exist_ok=True)
            kwargs["workdir"] = Path(workdir)
        if sweep_dir is not None and ("sweep_dir" in sig or has_var):
            kwargs["sweep_dir"] = Path(sweep_dir)
        metrics = fn(dict(params), seed, **kwargs)
        rec["metrics"] = _check_metrics(metrics)
    except Exception as err:  # the sweep goes on; the record carries the error
        rec.update(status="failed", metrics={}, error=f"{type(err).__name__}: {err}",
                   traceback=traceback.format_exc())
    rec["wall_s"] = time.perf_counter() - t0
    if marker is not None:
        marker.unlink(missing_ok=True)
    return rec


def _check_metrics(m) -> dict:
    """The runner's metrics as plain values: numbers (finite), strings, or None (not available: null in the
    record, empty in the table). A NaN or infinite number fails the case: it is a result gone wrong."""
    if not isinstance(m, dict):
        raise TypeError(f"a runner must return a dict of scalar metrics, got {type(m).__name__}")
    out = {}
    for k, v in m.items():
        if k in _RESERVED:
            raise ValueError(f"metric name {k!r} is reserved for the summary table ({', '.join(_RESERVED)})")
        v = _plain(v)
        if isinstance(v, bool):
            v = float(v)
        if v is not None and not isinstance(v, (int, float, str)):
            raise TypeError(f"metric {k!r} is not a scalar: {type(v).__name__}")
        if isinstance(v, (int, float)) and not math.isfinite(v):
            raise ValueError(f"metric {k!r} = {v!r} is not a finite number (return None for a metric that does "
                             "not apply)")
        out[str(k)] = float(v) if isinstance(v, int) else v
    return out


# ---------------------------------------------------------------------------------------------- execution
@dataclass
class SweepReport:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    out_dir : Path
        Output folder.
    n_cases, n_run, n_skipped : int
        Cases in the sweep; run now; skipped because already finished.
    n_ok, n_failed, n_crashed : int
        Final status counts over all cases.
    summary_csv : Path
        The summary table.
    wall_s : float
        Wall time of this call [s].
    """

    out_dir: Path
    n_cases: int
    n_run: int
    n_skipped: int
    n_ok: int
    n_failed: int
    n_crashed: int
    summary_csv: Path
    wall_s: float

    def to_dict(self) -> dict:
        return {k: (str(v) if isinstance(v, Path) else v) for k, v in self.__dict__.items()}


def case_path(out_dir: str | os.PathLike, cid: str) -> Path:
    """Record file of case ``cid``: ``OUT/cases/<id>.json``."""
    return Path(out_dir) / "cases" / f"{cid}.json"


def load_records(out_dir: str | os.PathLike, notice: bool = False) -> dict[str, dict]:
    """All readable case records in ``out_dir`` (id → record); an unreadable one (an empty or truncated file
    left by a copy or a full disk) is skipped — its case runs again — with a one-line notice on stderr when
    ``notice``."""
    recs = {}
    for p in sorted((Path(out_dir) / "cases").glob("*.json")):
        try:
            r = json.loads(p.read_text())
        except (OSError, ValueError) as err:
            if notice:
                sys.stderr.write(f"sweep: case record {p} is unreadable ({type(err).__name__}); its case runs "
                                 "again\n")
            continue
        if isinstance(r, dict) and r.get("status") in STATUSES:
            recs[p.stem] = r
    return recs


#: the files and folders a sweep writes into its output folder
SWEEP_FILES = ("sweep.json", "summary.csv", "distribution.csv", "cases", "plots", "running")


def check_out_folder(sweep: Sweep, out: Path) -> None:
    """Refuse an output folder that holds another sweep (another name, runner or scenario in its
    ``sweep.json``) or files of a sweep without its ``sweep.json``: the two would be mixed (cases, summary)."""
    if out.exists() and not out.is_dir():
        raise ParameterError("out_dir", str(out), "is a file: give a folder")
    check_writable_folder("out_dir", out)
    meta = out / "sweep.json"
    if meta.is_file():
        try:
            old = json.loads(meta.read_text())
        except (OSError, ValueError) as err:    # damaged (a copy, a full disk): rewritten by this run
            sys.stderr.write(f"sweep: {meta} is unreadable ({type(err).__name__}); it is written again\n")
            return
        if not isinstance(old, dict):
            raise ParameterError("out_dir", str(out), f"holds a {meta.name} that is not a sweep's; give another "
                                 "folder")
        mine = {"name": sweep.name, "runner": sweep.runner, "scenario": sweep.scenario}
        diff = [f"{k} {old.get(k)!r} (this sweep: {v!r})" for k, v in mine.items() if old.get(k) != v]
        if diff:
            raise ParameterError("out_dir", str(out), f"holds another sweep ({', '.join(diff)}): its cases and "
                                 "summary would be mixed with this one's; give another folder")
    elif out.is_dir():
        found = [n for n in SWEEP_FILES if (out / n).exists()]
        if found:
            raise ParameterError("out_dir", str(out), f"holds {', '.join(found)} but no sweep.json: not a folder "
                                 "of this sweep, its files would be replaced; give another folder")


def run_sweep(sweep: Sweep, out_dir: str | os.PathLike | None = None, *, executor: str = "local",
              workers: int | None = None, scheduler: str | None = None, quiet: bool = False,
              retry_failed: bool = False, max_attempts: int = 2, on_case_done: Callable | None = None,
              write_plots: bool = True) -> SweepReport:
    """Run every unfinished case of ``sweep`` and write records, the summary CSV and plots.

    Parameters
    ----------
    sweep : Sweep
        The sweep.
    out_dir : path, optional
        Output folder (default ``out/sweeps/<name>`` under the current directory).
    executor : {"local", "dask"}
        Local spawn-context process pool, or Dask distributed.
    workers : int, optional
        Worker processes (local pool, or the LocalCluster started for Dask) [-]; default ``os.cpu_count()``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); without it a LocalCluster is started.
    quiet : bool
        No progress bar.
    retry_failed : bool
        Re-run cases recorded as failed or crashed (finished "ok" cases are always skipped).
    max_attempts : int
        Worker-process deaths a case may cause before it is recorded as ``crashed`` [-].
    on_case_done : callable, optional
        ``f(case, record)`` called in this process after each record is written (a test hook).
    write_plots : bool
        Also write ``OUT/plots/*.png``.

    Returns
    -------
    SweepReport

    Raises
    ------
    ValueError, FileNotFoundError
        Before any case runs: bad arguments, a runner that cannot be imported, a failed
        ``runner.precheck(params, sweep_dir)`` (an optional attribute of the runner function, called for every
        case), an output folder that holds another sweep (:func:`check_out_folder`) or is in use by another
        process (:class:`~gearbox_mbs.io.FolderLock`).

    A killed run leaves at most temporary files, removed when the sweep is resumed; an interrupted one
    (Ctrl-C) writes the summary of the cases done before re-raising.
    """
    check_choice("executor", executor, ("local", "dask"))
    max_attempts = check_int("max_attempts", max_attempts, 1, 100)
    workers = check_int("workers", workers if workers is not None else (os.cpu_count() or 1), 1, 4096)
    t0 = time.perf_counter()
    out = Path(out_dir) if out_dir is not None else Path("out") / "sweeps" / sweep.name
    quiet = check_bool("quiet", quiet)
    retry_failed = check_bool("retry_failed", retry_failed)
    write_plots = check_bool("write_plots", write_plots)
    cases = sweep.cases()
    fn = resolve_runner(sweep.runner)  # fail now, not once per case, when the runner cannot be imported
    if callable(getattr(fn, "precheck", None)):
        for c in cases:   # e.g. the scenario script loads, the parameters are known ones
            fn.precheck(c.params, sweep.sweep_dir)
    check_out_folder(sweep, out)
    with FolderLock(out, "out_dir"):
        return _run_locked(sweep, out, cases, executor, workers, scheduler, quiet, retry_failed, max_attempts,
                           on_case_done, write_plots, t0)


def _run_locked(sweep, out, cases, executor, workers, scheduler, quiet, retry_failed, max_attempts, on_case_done,
                write_plots, t0) -> SweepReport:
    for folder in (out, out / "cases", *(out / "cases" / c.id for c in cases)):
        if folder.is_dir():
            remove_stale_temporaries(folder)   # left by a killed run (we hold the folder's lock)
    save_json_atomic(out / "sweep.json", {
        "name": sweep.name, "description": sweep.description, "runner": sweep.runner,
        "scenario": sweep.scenario, "seed": sweep.seed, "source": sweep.source,
        "varied": sweep.varied_names, "n_random": sweep.n_random,
        "cases": [{"id": c.id, "varied": c.varied, "seed": c.seed, "draw": c.draw} for c in cases]})
    (out / "cases").mkdir(parents=True, exist_ok=True)
    done = load_records(out, notice=True)
    finished = {cid for cid, r in done.items() if r["status"] == "ok" or not retry_failed}
    todo = [c for c in cases if c.id not in finished]
    n_skipped = len(cases) - len(todo)

    from tqdm.auto import tqdm
    bar = tqdm(total=len(cases), initial=n_skipped, desc=f"sweep {sweep.name}", unit="case", disable=quiet,
               dynamic_ncols=True)

    def record(case: Case, rec: dict, attempts: int):
        rec = {"id": case.id, "params": case.params, "varied": case.varied, "seed": case.seed,
               "draw": case.draw, "attempts": attempts, "runner": sweep.runner, **rec}
        save_json_atomic(case_path(out, case.id), rec)
        done[case.id] = rec
        bar.update(1)
        if rec["status"] != "ok":   # stderr: with --json stdout holds only the one JSON object
            bar.write(f"case {case.id} {rec['status']}: {rec['error']}", file=sys.stderr)
        if on_case_done is not None:
            on_case_done(case, rec)

    try:
        if todo:
            runner = _LocalRunner if executor == "local" else _DaskRunner
            runner(sweep, out, workers, scheduler, max_attempts, record).run(todo)
    except BaseException:       # interrupted: the table still shows what is done (the rest 'pending')
        bar.close()
        write_summary(sweep, out, cases=cases, records=done)
        raise
    bar.close()
    summary = write_summary(sweep, out, cases=cases, records=done)
    rows = summary_rows(sweep, cases, done)
    if sweep.n_random:
        save_csv_atomic(out / "distribution.csv", distribution_rows(sweep, rows),
                        ["group", "metric", "n", "mean", "std", "min", "p05", "p50", "p95", "max"])
    if write_plots:
        try:
            write_plot_files(sweep, out, rows)
        except Exception as err:  # plots are a convenience; never lose the table for them
            sys.stderr.write(f"sweep {sweep.name}: plots not written: {type(err).__name__}: {err}\n")
    st = [done[c.id]["status"] for c in cases if c.id in done]
    return SweepReport(out, len(cases), len(todo), n_skipped, st.count("ok"), st.count("failed"),
                       st.count("crashed"), summary, time.perf_counter() - t0)


def _crash_record(n: int, detail: str) -> dict:
    return {"status": "crashed", "metrics": {}, "traceback": "", "wall_s": float("nan"),
            "error": f"worker process died during this case on {n} attempt(s) ({detail})"}


class _LocalRunner:
    """Spawn-context process pool, rebuilt when a worker dies.

    The cases that were running when a worker died (known from the start markers the workers write) are
    set aside and, once everything else is done, retried one at a time on a one-worker pool, so that a death
    there names its case; a case whose worker dies ``max_attempts`` times while running alone is recorded as
    ``crashed``. (A case that merely shared the broken pool is thus never blamed.)
    """

    def __init__(self, sweep, out, workers, scheduler, max_attempts, record):
        self.sweep, self.out, self.workers, self.max_attempts = sweep, out, workers, max_attempts
        self._record = record
        self.markers = out / "running"
        self.markers.mkdir(parents=True, exist_ok=True)
        for p in self.markers.glob("*.start"):  # left by an interrupted run
            p.unlink(missing_ok=True)
        self.deaths: dict[str, int] = {}
        self.unfinished: set[str] = set()

    def record(self, c: Case, rec: dict, attempts: int):
        self.unfinished.discard(c.id)
        self._record(c, rec, attempts)

    def _args(self, c: Case):
        return (self.sweep.runner, c.params, c.seed, c.id, str(self.out / "cases" / c.id),
                str(self.sweep.sweep_dir), str(self.markers))

    def _batch(self, cases: list[Case], n_workers: int, one_by_one: bool = False) -> list[Case]:
        """Run ``cases`` on one fresh pool; return the cases that were running when the pool broke.

        With ``one_by_one`` the cases are submitted one after the other (quarantine) and the batch stops at the
        first death; the cases not reached stay unfinished.
        """
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool
        ex = ProcessPoolExecutor(max_workers=n_workers, mp_context=multiprocessing.get_context("spawn"))
        try:
            futs, broken = {}, False
            for group in ([[c] for c in cases] if one_by_one else [cases]):
                new = {ex.submit(execute_case, *self._args(c)): c for c in group}
                futs.update(new)
                pending = set(new)
                while pending:
                    fin, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for f in fin:
                        c = futs[f]
                        try:
                            rec = f.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        self.record(c, rec, self.deaths.get(c.id, 0) + 1)
                if broken:
                    break
            if not broken:
                return []
            ex.shutdown(wait=True)
            suspects = []
            for c in cases:
                m = self.markers / f"{c.id}.start"
                if c.id in self.unfinished and m.exists():
                    m.unlink()
                    self.deaths[c.id] = self.deaths.get(c.id, 0) + 1
                    suspects.append(c)
            if not suspects and all(c.id in self.unfinished for c in cases):
                raise RuntimeError("the process pool broke before any case started: can the worker processes "
                                   "import gearbox_mbs and the runner (sys.path, PYTHONPATH)?")
            return suspects
        except BaseException:
            for p in list((getattr(ex, "_processes", None) or {}).values()):
                p.terminate()  # Ctrl-C / hook: do not wait for the running cases
            raise
        finally:
            ex.shutdown(wait=False, cancel_futures=True)

    def run(self, todo: list[Case]):
        self.unfinished = {c.id for c in todo}
        pending, quarantine = list(todo), []
        while pending:  # parallel phase
            quarantine += self._batch(pending, self.workers)
            q = {c.id for c in quarantine}
            pending = [c for c in todo if c.id in self.unfinished and c.id not in q]
        alone: dict[str, int] = {}
        while quarantine:  # one at a time on one worker: a death now is the running case's own
            for c in self._batch(quarantine, 1, one_by_one=True):
                alone[c.id] = alone.get(c.id, 0) + 1
                if alone[c.id] >= self.max_attempts:
                    self.record(c, _crash_record(self.deaths[c.id], "local process pool"), self.deaths[c.id])
            quarantine = [c for c in quarantine if c.id in self.unfinished]


class _DaskRunner:
    """Dask distributed: a worker death makes the scheduler reschedule the task (``allowed-failures``)."""

    def __init__(self, sweep, out, workers, scheduler, max_attempts, record):
        self.sweep, self.out, self.workers, self.scheduler = sweep, out, workers, scheduler
        self.max_attempts, self.record = max_attempts, record

    def run(self, todo: list[Case]):
        try:
            import dask
            from distributed import Client, LocalCluster, as_completed
            from distributed.scheduler import KilledWorker
        except ImportError:
            raise ValueError('--executor dask needs dask.distributed: pip install "gearbox_mbs[dask]" '
                             '(or pip install "dask[distributed]")') from None
        cluster = None
        with dask.config.set({"distributed.scheduler.allowed-failures": self.max_attempts - 1}):
            if self.scheduler:
                client = Client(self.scheduler)
            else:
                import warnings
                with warnings.catch_warnings():  # the health-check HTTP server moves off a busy port 8787
                    warnings.filterwarnings("ignore", message="Port .* is already in use")
                    cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
                client = Client(cluster)
        futs = {}
        try:
            for c in todo:
                f = client.submit(execute_case, self.sweep.runner, c.params, c.seed, c.id,
                                  str(self.out / "cases" / c.id), str(self.sweep.sweep_dir), None,
                                  key=f"gearbox-case-{c.id}", pure=False)
                futs[f.key] = (f, c)
            for f in as_completed([f for f, _ in futs.values()]):
                c = futs[f.key][1]
                try:
                    rec = f.result()
                    self.record(c, rec, 1)
                except KilledWorker as err:
                    self.record(c, _crash_record(self.max_attempts, f"dask: {err}"), self.max_attempts)
        except BaseException:
            client.cancel([f for f, _ in futs.values()])
            raise
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


# ------------------------------------------------------------------------------------------------ summary
def summary_rows(sweep: Sweep, cases: list[Case] | None = None, records: dict | None = None,
                 out_dir=None) -> list[dict]:
    """One row per case (sweep order): ``case_id, status, <varied>..., <metrics>..., error``.

    Cases without a record yet have status ``pending``. Wall times are left out so that the table of a
    deterministic runner is the same whatever the executor, worker count or interruptions.
    """
    cases = sweep.cases() if cases is None else cases
    records = load_records(out_dir) if records is None else records
    rows = []
    for c in cases:
        r = records.get(c.id)
        row = {"case_id": c.id, "status": r["status"] if r else "pending"}
        if sweep.n_random:
            row["draw"] = c.draw
        row.update(c.varied)
        if r:
            row.update(r.get("metrics", {}))
            row["error"] = r.get("error", "").splitlines()[0] if r.get("error") else ""
        else:
            row["error"] = ""
        rows.append(row)
    return rows


def _fieldnames(sweep: Sweep, rows: list[dict]) -> list[str]:
    head = ["case_id", "status", *(["draw"] if sweep.n_random else []), *sweep.varied_names]
    metrics = []
    for r in rows:
        metrics += [k for k in r if k not in head and k != "error" and k not in metrics]
    return [*head, *metrics, "error"]


def write_summary(sweep: Sweep, out_dir, cases=None, records=None) -> Path:
    """Write ``OUT/summary.csv`` (see :func:`summary_rows`) atomically; return its path."""
    rows = summary_rows(sweep, cases, records, out_dir)
    rows = [{k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows]
    return save_csv_atomic(Path(out_dir) / "summary.csv", rows, _fieldnames(sweep, rows))


def distribution_rows(sweep: Sweep, rows: list[dict], metrics: list[str] | None = None) -> list[dict]:
    """Statistics of each metric over the ok cases, per grid/list group (the random-sweep result table).

    Returns rows ``group, metric, n, mean, std, min, p05, p50, p95, max`` (quantiles with linear
    interpolation; ``std`` with ddof = 1); non-finite values are left out of ``n`` and the statistics.
    """
    ok = [r for r in rows if r["status"] == "ok"]
    out = []
    for label, rs in _groups(sweep, ok).items():
        for m in (_numeric_metrics(sweep, rows) if metrics is None else metrics):
            v = np.array([r[m] for r in rs if isinstance(r.get(m), (int, float))], float)
            v = v[np.isfinite(v)]
            st = {"group": label, "metric": m, "n": int(v.size)}
            if v.size:
                q = np.quantile(v, [0.05, 0.5, 0.95])
                st.update(mean=float(v.mean()), std=float(v.std(ddof=1)) if v.size > 1 else float("nan"),
                          min=float(v.min()), p05=float(q[0]), p50=float(q[1]), p95=float(q[2]),
                          max=float(v.max()))
            out.append(st)
    return out


def _numeric_metrics(sweep: Sweep, rows):
    names = list(sweep.varied_names)
    for r in rows:
        if r["status"] != "ok":
            continue
        for k, v in r.items():
            if k in ("case_id", "status", "draw", "error") or k in names:
                continue
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                names.append(k)
    return names[len(sweep.varied_names):]


def plot_metric_vs_parameters(sweep: Sweep, rows: list[dict], metric: str):
    """Figure: ``metric`` of the ok cases against each varied numeric parameter (one panel each)."""
    from matplotlib.figure import Figure
    params = [p for p in sweep.varied_names if all(isinstance(r[p], (int, float)) for r in rows)]
    fig = Figure(figsize=(4.2 * max(len(params), 1), 3.4), layout="constrained")
    axes = fig.subplots(1, max(len(params), 1), squeeze=False)[0]
    ok = [r for r in rows if r["status"] == "ok" and isinstance(r.get(metric), (int, float))]
    for ax, p in zip(axes, params):
        groups = _groups(sweep, ok, exclude=p)
        for label, rs in groups.items():
            rs = sorted(rs, key=lambda r: r[p])
            x, y = [r[p] for r in rs], [r[metric] for r in rs]
            style = "o-" if not sweep.n_random else "o"
            ax.plot(x, y, style, ms=3 if sweep.n_random else 5, label=label or None,
                    alpha=0.6 if sweep.n_random else 1.0)
        ax.set_xlabel(p)
        ax.set_ylabel(metric)
        ax.grid(True, alpha=0.3)
        if len(groups) > 1:
            ax.legend(fontsize=7)
    fig.suptitle(f"{sweep.name}: {metric}")
    return fig


def _groups(sweep: Sweep, rows, exclude=None) -> dict[str, list]:
    """Rows grouped by the values of the non-random varied parameters other than ``exclude``."""
    keys = [k for k in (*sweep.grid, *sweep.lists) if k != exclude]
    if sweep.n_random == 0 and exclude is not None:
        keys = []  # a grid: plot everything against each parameter
    out: dict[str, list] = {}
    for r in rows:
        out.setdefault(", ".join(f"{k}={r[k]:g}" if isinstance(r[k], (int, float)) else f"{k}={r[k]}"
                                 for k in keys), []).append(r)
    return out


def plot_distribution(sweep: Sweep, rows: list[dict], metric: str):
    """Figure: histogram and empirical CDF of ``metric`` over the ok cases, one curve per grid/list group."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(9, 3.4), layout="constrained")
    ax_h, ax_c = fig.subplots(1, 2)
    ok = [r for r in rows if r["status"] == "ok" and isinstance(r.get(metric), (int, float))
          and math.isfinite(r[metric])]
    groups = _groups(sweep, ok)
    allv = [r[metric] for r in ok]
    bins = np.histogram_bin_edges(allv, bins=max(5, int(np.sqrt(len(allv) / max(len(groups), 1))))) \
        if allv else 10
    for label, rs in groups.items():
        v = np.sort([r[metric] for r in rs])
        ax_h.hist(v, bins=bins, alpha=0.5, label=label or None)
        ax_c.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=label or None)
    ax_h.set_xlabel(metric)
    ax_h.set_ylabel("cases")
    ax_c.set_xlabel(metric)
    ax_c.set_ylabel("empirical CDF")
    for ax in (ax_h, ax_c):
        ax.grid(True, alpha=0.3)
        ax.tick_params(axis="x", labelrotation=30)
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=7)
    fig.suptitle(f"{sweep.name}: distribution of {metric} ({len(ok)} cases)")
    return fig


def write_plot_files(sweep: Sweep, out_dir, rows: list[dict], metrics: list[str] | None = None) -> list[Path]:
    """Save metric-vs-parameter plots (and distributions for random sweeps) to ``OUT/plots/``.

    ``metrics`` restricts the plotted metrics (default: every numeric metric of the ok cases).
    """
    plots = Path(out_dir) / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    paths = []
    for m in (_numeric_metrics(sweep, rows) if metrics is None else metrics):
        figs = [("vs", plot_metric_vs_parameters(sweep, rows, m))]
        if sweep.n_random:
            figs.append(("dist", plot_distribution(sweep, rows, m)))
        for kind, fig in figs:
            paths.append(save_figure_atomic(fig, plots / f"{m}_{kind}.png", dpi=110))
    return paths
