"""Sweeps on Dask distributed: the same table as the local process pool; worker deaths and kills survived."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("distributed")

from gearbox_mbs.workflows import sweep as sw  # noqa: E402
from helpers import FAULTY, interrupt_after, small_sweep  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    """One two-worker LocalCluster (separate processes, no dashboard) for the whole module."""
    import warnings
    from distributed import LocalCluster
    with warnings.catch_warnings():  # its health-check HTTP server moves off a busy port 8787: harmless
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield c
    c.close()


@pytest.fixture(scope="module")
def pool_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("pool")
    sw.run_sweep(small_sweep(), out, workers=2, quiet=True, write_plots=False)
    return (out / "summary.csv").read_text()


@pytest.mark.slow      # ≈ 10 s under load: outside the default suite's budget, run in CI's selection
def test_dask_cluster_gives_the_same_table_as_the_process_pool(cluster, pool_table, tmp_path):
    rep = sw.run_sweep(small_sweep(), tmp_path, executor="dask", scheduler=cluster.scheduler_address,
                       quiet=True, write_plots=False)
    assert rep.n_ok == rep.n_cases == 6
    # a deterministic runner with the same per-case seeds: bit-identical metrics, whatever ran them
    assert (tmp_path / "summary.csv").read_text() == pool_table
    pids = {r["pid"] for r in sw.load_records(tmp_path).values()}
    assert os.getpid() not in pids  # the cases really ran in the cluster's worker processes


@pytest.mark.slow
def test_dask_worker_killed_during_a_case_is_rescheduled(cluster, tmp_path):
    marker = tmp_path / "died"
    s = sw.sweep_from_dict({"name": "kd", "runner": FAULTY, "seed": 7, "base": {"f_n_hz": 20.0, "zeta": 0.2},
                            "list": {"f_drive_hz": [10.0, 12.0, 14.0, 16.0],
                                     "fault": ["", "exit-once", "", ""], "marker": [str(marker)] * 4}})
    rep = sw.run_sweep(s, tmp_path / "out", executor="dask", scheduler=cluster.scheduler_address, quiet=True,
                       write_plots=False)
    assert marker.exists() and rep.n_ok == 4


@pytest.mark.slow
def test_dask_local_cluster_started_by_the_sweep_and_resume(pool_table, tmp_path):
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(small_sweep(), tmp_path, executor="dask", workers=2, quiet=True, on_case_done=interrupt_after(2),
                     write_plots=False)
    rep = sw.run_sweep(small_sweep(), tmp_path, executor="dask", workers=2, quiet=True, write_plots=False)
    assert rep.n_skipped >= 2 and rep.n_ok == 6
    assert (tmp_path / "summary.csv").read_text() == pool_table
