"""``gearbox-mbs sweep SWEEP``: run a scenario or tolerance sweep (local process pool or Dask), resumable."""

from __future__ import annotations

import re
from pathlib import Path

from gearbox_mbs.cli.run import add_cache_dir_argument
from gearbox_mbs.errors import ParameterError, check_int

#: library field → the option it comes from (errors name the option the user typed)
_OPTIONS = {"out_dir": "--out", "workers": "--workers", "max_attempts": "--max-attempts"}


def add_arguments(parser):
    from gearbox_mbs.catalog import sweep_names
    parser.add_argument("sweep", metavar="SWEEP", help="a bundled sweep (" + ", ".join(sweep_names()) + ") or a sweep "
                        "definition (.toml, or .py defining SWEEP)")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes (default: CPU count); for Dask, of the LocalCluster started")
    parser.add_argument("--executor", choices=("local", "dask"), default="local",
                        help="local process pool (default) or dask.distributed")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="address of a running Dask scheduler (implies --executor dask); "
                             "without it a LocalCluster is started")
    parser.add_argument("--out", metavar="DIR", default=None, help="output folder (default out/sweeps/NAME)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="re-run cases recorded as failed or crashed (finished cases are always skipped)")
    parser.add_argument("--max-attempts", type=int, default=2,
                        help="worker deaths a case may cause before it is recorded as crashed (default 2)")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                        help="override or add a [base] parameter (VALUE in TOML syntax, else a string), "
                             "e.g. --set level=test --set housing=rigid; changes the case ids")
    parser.add_argument("--formulation", default=None, choices=["linear", "nonlinear"],
                        help="gearbox model of the cases (sets the base parameter 'formulation'; default: the "
                             "sweep file's, else linear)")
    parser.add_argument("--list", action="store_true", help="only list the cases (id, seed, varied values)")
    parser.add_argument("--no-plots", action="store_true", help="write the summary table only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_cache_dir_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


#: text that --set cannot take as a bare string: the start of a TOML list, table, quoted string or number
_TOML_START = re.compile(r"^([\[{\"']|[+-]?\.?\d|[+-]?(nan|inf)$|(true|false)$)", re.IGNORECASE)


def _value(key: str, text: str):
    """A ``--set`` value: TOML (``0.5``, ``true``, ``"text"``, ``[1, 2]``), or else bare text as a string
    (``test``, ``my_case.py``, ``x y``); text that starts like a TOML value but is not one is refused
    (``[1,`` or ``1.5.2`` is no string)."""
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except Exception as err:
        if text and not _TOML_START.match(text):
            return text
        why = str(err).split("(")[0].strip() or type(err).__name__
        raise ParameterError(f"--set {key}", text, f"is not a TOML value ({why}): numbers 0.5, booleans true/false, "
                             'lists [1, 2], strings "quoted" (text not starting like one of these, such as test, is taken as a string)') from None


def with_base(sweep, items: list[str]):
    """The sweep with ``KEY=VALUE`` items merged into its base parameters (a new, validated Sweep)."""
    import dataclasses
    base = dict(sweep.base)
    for it in items:
        key, sep, val = it.partition("=")
        if not sep or not key.strip():
            raise ParameterError("--set", it, "must be KEY=VALUE")
        key = key.strip()
        if key in sweep.varied_names:
            raise ParameterError("--set", it, f"{key} is varied by the sweep (grid/list/random), not a [base] "
                                 "parameter")
        base[key] = _value(key, val.strip())
    return dataclasses.replace(sweep, base=base)


def run(args) -> int:
    from gearbox_mbs.cli import emit_json
    from gearbox_mbs.workflows.sweep import load_sweep, run_sweep

    sweep = load_sweep(args.sweep)
    items = list(args.set) + ([f"formulation={args.formulation}"] if args.formulation else [])
    if items:
        sweep = with_base(sweep, items)
    if args.list:
        cases = sweep.cases()
        if args.json:
            emit_json({"sweep": sweep.name, "n_cases": len(cases),
                       "cases": [{"id": c.id, "seed": c.seed, "draw": c.draw, **c.varied} for c in cases]})
        else:
            for c in cases:
                print(c.id, " ".join(f"{k}={v}" for k, v in c.varied.items()))
        return 0
    executor = "dask" if args.scheduler else args.executor
    if args.workers is not None:
        check_int("--workers", args.workers, 1, 4096)
    check_int("--max-attempts", args.max_attempts, 1, 100)
    if any(c.params.get("housing", "rigid") != "rigid" for c in sweep.cases()):
        from gearbox_mbs.cli import require_cache_folder
        require_cache_folder("housing")
    try:
        rep = run_sweep(sweep, args.out, executor=executor, workers=args.workers, scheduler=args.scheduler,
                        quiet=args.quiet or args.json, retry_failed=args.retry_failed,
                        max_attempts=args.max_attempts, write_plots=not args.no_plots)
    except ParameterError as err:
        if err.field not in _OPTIONS:
            raise
        raise ParameterError(_OPTIONS[err.field], err.value, err.valid) from None
    except (RuntimeError, OSError) as err:  # the executor itself failed (not a case): one line, exit 2
        if isinstance(err, (FileNotFoundError, PermissionError, IsADirectoryError, NotADirectoryError)):
            raise
        raise ValueError(f"{type(err).__name__}: {err}") from None
    if args.json:
        emit_json({"sweep": sweep.name, "executor": executor, **rep.to_dict()})
    else:
        print(f"sweep {sweep.name}: {rep.n_cases} cases ({rep.n_skipped} already done, {rep.n_run} run): "
              f"{rep.n_ok} ok, {rep.n_failed} failed, {rep.n_crashed} crashed; "
              f"table {Path(rep.summary_csv)}")
    return 0 if rep.n_ok == rep.n_cases else 1
