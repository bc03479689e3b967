"""Overhead of the sweep executors: the same oscillator sweep serially in-process, on the local process pool and
on a Dask LocalCluster; prints wall times and their ratios to the serial run measured in the same process.

    PYTHONPATH=. python validation/sweeps_overhead.py [--cases 40] [--workers 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from gearbox_mbs.workflows import sweep as sw


def make(n: int) -> sw.Sweep:
    return sw.sweep_from_dict({"name": "overhead", "runner": "gearbox_mbs.workflows.sweep_runners:oscillator_case",
                               "seed": 3, "base": {"f_n_hz": 20.0, "zeta": 0.1},
                               "random": {"n": n, "f_drive_hz": {"dist": "uniform", "low": 10.0, "high": 30.0}}})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    s = make(a.cases)
    t0 = time.perf_counter()
    for c in s.cases():
        sw.execute_case(s.runner, c.params, c.seed, c.id, None, None)
    serial = time.perf_counter() - t0
    print(f"{a.cases} cases, {a.workers} workers; serial in-process: {serial:.2f} s "
          f"({1e3 * serial / a.cases:.1f} ms/case)")
    tables = {}
    for ex in ("local", "dask"):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            rep = sw.run_sweep(s, d, executor=ex, workers=a.workers, quiet=True, write_plots=False)
            wall = time.perf_counter() - t0
            tables[ex] = (Path(d) / "summary.csv").read_text()
            t0 = time.perf_counter()
            sw.run_sweep(s, d, executor=ex, workers=a.workers, quiet=True, write_plots=False)
            resume = time.perf_counter() - t0
        print(f"{ex:5s}: {wall:.2f} s = {wall / serial:.2f} × serial ({rep.n_ok}/{rep.n_cases} ok); "
              f"re-run with everything done: {resume:.2f} s")
    print("tables identical:", tables["local"] == tables["dask"])


if __name__ == "__main__":
    main()
