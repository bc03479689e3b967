"""Sweep execution: one case in a worker, the local process pool and Dask, resumable records."""

from __future__ import annotations

import inspect
import json
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable


from gearbox_mbs.errors import check_bool, check_choice, check_int, ParameterError
from gearbox_mbs.io import (check_writable_folder, FolderLock, remove_stale_temporaries, save_csv_atomic,
                            save_json_atomic)
from gearbox_mbs.workflows.sweep_report import distribution_rows, summary_rows, write_plot_files, write_summary
from gearbox_mbs.workflows.sweep_spec import (Case, case_path, jsonable, load_records, RESERVED_COLUMNS,
                                              resolve_runner, Sweep, SWEEP_FILES)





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
        rec["metrics"] = check_metrics(metrics)
    except Exception as err:  # the sweep goes on; the record carries the error
        rec.update(status="failed", metrics={}, error=f"{type(err).__name__}: {err}",
                   traceback=traceback.format_exc())
    rec["wall_s"] = time.perf_counter() - t0
    if marker is not None:
        marker.unlink(missing_ok=True)
    return rec


def check_metrics(m) -> dict:
    """The runner's metrics as plain values: numbers (finite), strings, or None (not available: null in the
    record, empty in the table). A NaN or infinite number fails the case: it is a result gone wrong."""
    if not isinstance(m, dict):
        raise TypeError(f"a runner must return a dict of scalar metrics, got {type(m).__name__}")
    out = {}
    for k, v in m.items():
        if k in RESERVED_COLUMNS:
            raise ValueError(f"metric name {k!r} is reserved for the summary table ({', '.join(RESERVED_COLUMNS)})")
        v = jsonable(v)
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


