"""Sweep definition: the file format, stable case ids, seeded draws (the format: :mod:`gearbox_mbs.workflows.sweep`)."""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from gearbox_mbs.catalog import call_script, import_file_module, is_path, sweep_path
from gearbox_mbs.errors import check_choice, check_int, check_real, ParameterError

DEFAULT_RUNNER = "gearbox_mbs.workflows.sweep_runners:run_scenario_case"
STATUSES = ("ok", "failed", "crashed")
RESERVED_COLUMNS = ("case_id", "status", "draw", "error")
_DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "loguniform": ("low", "high"),
                  "choice": ("values",)}
_TOP_KEYS = {"name", "description", "runner", "scenario", "seed", "base", "grid", "list", "random", "metrics"}


# --------------------------------------------------------------------------------------------- definition
def canonical_json(obj) -> str:
    """Canonical JSON text of ``obj``: sorted keys, no spaces, numpy scalars as Python numbers, no NaN."""
    return json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(params: dict) -> str:
    """Stable id of a case: first 16 hex digits of SHA-256 of ``canonical_json(params)``."""
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()[:16]


def jsonable(obj):
    """``obj`` as plain JSON values: dict keys as str, tuples and arrays as lists, numpy scalars as numbers,
    paths as str."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _check_finite(field: str, value) -> None:
    """Refuse NaN and ±inf anywhere in a parameter value (they have no canonical JSON, hence no case id)."""
    v = jsonable(value)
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
        return [jsonable(v) for v in spec]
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
    return jsonable(spec["values"][int(rng.integers(len(spec["values"])))])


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
                c.update({k: jsonable(v[j]) for k, v in self.lists.items()})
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
                params = {**jsonable(self.base), **varied}
                if self.scenario is not None:
                    params["scenario"] = self.scenario
                if self.metrics:
                    params["metrics"] = jsonable(self.metrics)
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
    """Read a sweep from a ``.toml`` file or from a ``.py`` script defining ``SWEEP`` (a dict) or ``sweep()``,
    or a bundled sweep by name (``"tolerance_mc"``, :func:`gearbox_mbs.catalog.sweep_names`)."""
    if not is_path(path) and not Path(path).suffix and not Path(path).is_file():
        path = sweep_path(str(path))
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


# ------------------------------------------------------------------------------ output folder layout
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
