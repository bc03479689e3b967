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

The code is in three parts: :mod:`~gearbox_mbs.workflows.sweep_spec` (definition, ids, draws, the output
folder's layout), :mod:`~gearbox_mbs.workflows.sweep_execute` (workers, pools, records) and
:mod:`~gearbox_mbs.workflows.sweep_report` (tables and plots); this module is the one users import.
"""

from gearbox_mbs.workflows.sweep_execute import SweepReport, check_out_folder, execute_case, run_sweep
from gearbox_mbs.workflows.sweep_report import (distribution_rows, plot_distribution, plot_metric_vs_parameters,
                                                summary_rows, write_plot_files, write_summary)
from gearbox_mbs.workflows.sweep_spec import (DEFAULT_RUNNER, STATUSES, SWEEP_FILES, Case, Sweep, canonical_json,
                                              case_id, case_path, load_records, load_sweep, resolve_runner,
                                              sweep_from_dict)

__all__ = ["Case", "Sweep", "SweepReport", "DEFAULT_RUNNER", "STATUSES", "SWEEP_FILES", "canonical_json", "case_id",
           "case_path", "check_out_folder", "distribution_rows", "execute_case", "load_records", "load_sweep",
           "plot_distribution", "plot_metric_vs_parameters", "resolve_runner", "run_sweep", "summary_rows",
           "sweep_from_dict", "write_plot_files", "write_summary"]
