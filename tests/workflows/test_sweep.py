"""Sweeps: stable ids, seeded draws, resumable and fault-tolerant execution on a process pool and on Dask.

All runs use the loopback runner ``gearbox_mbs.workflows.sweep_runners:oscillator_case`` (a damped oscillator with a
closed-form steady amplitude), or :func:`faulty_case` below, which wraps it with injected faults.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.workflows import sweep as sw
from gearbox_mbs.workflows.sweep_runners import amplitude_at, oscillator_case
from helpers import FAULTY, REPO, TESTS_DIR, interrupt_after, small_sweep

ROOT = REPO   # the checkout (models/, docs/)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small sweep, run once uninterrupted on a 2-worker local pool."""
    out = tmp_path_factory.mktemp("ref")
    rep = sw.run_sweep(small_sweep(), out, workers=2, quiet=True, write_plots=False)
    return out, rep


def _table(out) -> str:
    return (Path(out) / "summary.csv").read_text()


# ------------------------------------------------------------------------------------------ definition
def test_case_id_independent_of_parameter_order():
    a = {"tilt_deg": 0.01, "speed_rpm": 300.0, "metrics": {"pair": "p-g", "sensor": "s1"}, "scenario": "x.py"}
    b = {"metrics": {"sensor": "s1", "pair": "p-g"}, "scenario": "x.py", "speed_rpm": 300.0, "tilt_deg": 0.01}
    assert sw.case_id(a) == sw.case_id(b)
    assert sw.case_id(a) != sw.case_id({**a, "tilt_deg": 0.02})
    # the same sweep written with its tables/keys in another order gives the same case ids
    d1 = {"name": "s", "seed": 3, "base": {"x": 1.0, "y": 2.0}, "grid": {"a": [1, 2], "b": [3.0, 4.0]}}
    d2 = {"grid": {"b": [3.0, 4.0], "a": [1, 2]}, "base": {"y": 2.0, "x": 1.0}, "seed": 3, "name": "s"}
    ids1 = {c.id for c in sw.sweep_from_dict(d1).cases()}
    assert ids1 == {c.id for c in sw.sweep_from_dict(d2).cases()} and len(ids1) == 4


def test_grid_list_random_product_and_values():
    s = sw.sweep_from_dict({"name": "g", "seed": 1, "grid": {"tilt_deg": {"start": 0.0, "stop": 0.03, "num": 7},
                                                               "crowning_m": [0.0, 2e-5]},
                            "list": {"speed_rpm": [300.0, 236.0], "torque_nm": [5e5, 4e5]},
                            "random": {"n": 3, "ecc_m": {"dist": "uniform", "low": 0.0, "high": 2e-4}}})
    cases = s.cases()
    assert len(cases) == 7 * 2 * 2 * 3
    # 0.03/6 steps written as decimals (no 0.015000000000000001): the id of a file listing them is the same
    assert sorted({c.varied["tilt_deg"] for c in cases}) == [0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03]
    # list entries are zipped, not crossed
    assert {(c.varied["speed_rpm"], c.varied["torque_nm"]) for c in cases} == {(300.0, 5e5), (236.0, 4e5)}
    # every grid/list combination sees the same three draws (common random numbers)
    assert len({c.varied["ecc_m"] for c in cases}) == 3
    with pytest.raises(ValueError, match="list"):
        sw.sweep_from_dict({"name": "bad", "list": {"a": [1, 2], "b": [1]}})
    with pytest.raises(ValueError, match="random.e.high"):
        sw.sweep_from_dict({"name": "bad", "random": {"n": 2, "e": {"dist": "uniform", "low": 1.0, "high": 0.0}}})


def test_random_draws_reproducible_and_independent_per_case():
    def draws(seed, n):
        s = sw.sweep_from_dict({"name": "r", "seed": seed, "random": {
            "n": n, "u": {"dist": "uniform", "low": 0.0, "high": 1.0}, "v": {"dist": "uniform", "low": 0.0,
                                                                           "high": 1.0}}})
        return s.cases()

    n = 2000
    c1, c2 = draws(11, n), draws(11, n)
    assert [c.params for c in c1] == [c.params for c in c2] and [c.seed for c in c1] == [c.seed for c in c2]
    # draw i depends on (seed, i) only: a shorter sweep holds the same first cases
    assert [c.params for c in draws(11, 10)] == [c.params for c in c1[:10]]
    other = draws(12, 10)
    assert all(a.params["u"] != b.params["u"] for a, b in zip(other, c1))
    u = np.array([c.params["u"] for c in c1])
    v = np.array([c.params["v"] for c in c1])
    # uniform marginal: Kolmogorov–Smirnov distance below the 1 % critical value 1.63/sqrt(n)
    ks = np.max(np.abs(np.sort(u) - (np.arange(1, n + 1) - 0.5) / n)) + 0.5 / n
    assert ks < 1.63 / math.sqrt(n)
    # independence between consecutive cases and between two parameters of one case: |r| < 4 sigma = 4/sqrt(n)
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 4 / math.sqrt(n)
    assert abs(np.corrcoef(u, v)[0, 1]) < 4 / math.sqrt(n)
    assert len({c.seed for c in c1}) == n  # one runner stream per case


def test_load_sweep_toml_and_python(tmp_path):
    (tmp_path / "s.toml").write_text('name = "t"\nseed = 5\n[grid]\nx = [1.0, 2.0]\n[metrics]\npair = "p"\n')
    (tmp_path / "s.py").write_text('SWEEP = {"name": "t", "seed": 5, "grid": {"x": [1.0, 2.0]}, '
                                   '"metrics": {"pair": "p"}}\n')
    a, b = sw.load_sweep(tmp_path / "s.toml"), sw.load_sweep(tmp_path / "s.py")
    assert [c.id for c in a.cases()] == [c.id for c in b.cases()]
    assert a.cases()[0].params == {"x": 1.0, "metrics": {"pair": "p"}}
    (tmp_path / "bad.toml").write_text('name = "t"\ngird = 1\n')
    with pytest.raises(ValueError, match="gird"):
        sw.load_sweep(tmp_path / "bad.toml")


def test_shipped_sweeps_load():
    from gearbox_mbs.catalog import sweep_names

    assert {"tilt_sweep", "tolerance_mc", "oscillator_demo"} <= set(sweep_names())      # bundled, by name
    root = REPO / "models" / "sweeps"
    tilt = sw.load_sweep("tilt_sweep")
    assert [c.varied["tilt_deg"] for c in tilt.cases()] == [0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03]
    mc = sw.load_sweep("tolerance_mc").cases()
    crown = sorted({c.params["crowning_m"] for c in mc})
    assert crown == [0.0, 2e-5]  # 0.02 mm
    t = np.array([c.params["tilt_deg"] for c in mc])
    e = np.array([c.params["eccentricity_m"] for c in mc])
    assert 0 <= t.min() and t.max() <= 0.03 and 0 <= e.min() and e.max() <= 2e-4  # 0.03°, 0.2 mm
    relief = sw.load_sweep(root / "tip_relief.toml").cases()   # 11 amounts × 2 speeds (a checkout's models/)
    assert len(relief) == 22 and max(c.params["tip_relief_um"] for c in relief) == 340.0
    with pytest.raises(ParameterError, match="bundled sweep"):
        sw.load_sweep("no_such_sweep")
    assert {(c.params["speed_rpm"], c.params["t_end_s"]) for c in relief} == {(600.0, 0.5), (150.0, 0.8)}


# --------------------------------------------------------------------------------------------- runners
def test_amplitude_at_recovers_known_lines():
    fs, T = 5000.0, 0.73  # a record that is not a whole number of periods of either line
    t = np.arange(int(fs * T)) / fs
    x = 3.0 + 2.5 * np.cos(2 * np.pi * 226.2 * t + 0.4) + 0.7 * np.sin(2 * np.pi * 37.0 * t)
    # Hann sidelobes of the other line (≥ 189 Hz away, ~140 bins) are below 1e-5 of it: 0.1 % is ample
    assert amplitude_at(x, t, 226.2) == pytest.approx(2.5, rel=1e-3)
    assert amplitude_at(x, t, 37.0) == pytest.approx(0.7, rel=1e-3)


def test_oscillator_runner_matches_closed_form():
    for r in (0.5, 1.0, 1.3):
        m = oscillator_case({"f_n_hz": 20.0, "f_drive_hz": 20.0 * r, "zeta": 0.1}, 0)
        # RK4 at 64 steps/period: phase error ~1e-7; the transient is decayed to e^-12: 1e-4 relative is ample
        assert m["amplitude_m"] == pytest.approx(m["amplitude_analytic_m"], rel=1e-4)
    # at resonance the amplification is 1/(2ζ) of the static deflection F/k
    k = (2 * np.pi * 20.0) ** 2
    assert m["amplitude_analytic_m"] == pytest.approx(1.0 / k / math.sqrt((1 - 1.69) ** 2 + (0.26) ** 2))


@pytest.mark.slow      # ≈ 3 s under load: outside the default suite's budget, run in CI's selection
def test_scenario_adapter_through_a_sweep(tmp_path):
    """The default runner imports the scenario named in the sweep, passes the overrides, reads its file."""
    scen = tmp_path / "models" / "scenarios" / "fake.py"
    scen.parent.mkdir(parents=True)
    scen.write_text(
        "import sys\nsys.path.insert(0, %r)\nfrom helpers import synthetic_results\n"
        "def run_case(params, *, seed, out, quiet):\n"
        "    if params['tilt_deg'] < 0: raise ValueError('tilt_deg must be >= 0')\n"
        "    synthetic_results(out, 250.0, 1e3 * (1 + 100 * params['tilt_deg']), 1e3, (0, 0, 1.0), 1e-6, 1e4)\n"
        % str(TESTS_DIR))
    sweep_file = tmp_path / "models" / "sweeps" / "s.toml"
    sweep_file.parent.mkdir(parents=True)
    sweep_file.write_text('name = "fake"\nscenario = "models/scenarios/fake.py"\n'
                          '[grid]\ntilt_deg = [-0.01, 0.0, 0.02]\n')
    rep = sw.run_sweep(sw.load_sweep(sweep_file), tmp_path / "out", workers=2, quiet=True, write_plots=False)
    rows = {float(r["tilt_deg"]): r for r in _csv(tmp_path / "out" / "summary.csv")}
    assert rep.n_ok == 2 and rep.n_failed == 1
    assert rows[-0.01]["status"] == "failed" and "tilt_deg must be >= 0" in rows[-0.01]["error"]
    assert float(rows[0.02]["mesh_force_amp_L_n"]) == pytest.approx(3e3, rel=1e-3)
    # a scenario without an entry point, or a missing one, stops the sweep before any case runs
    (scen.parent / "plain.py").write_text("X = 1\n")
    for name, msg in (("plain.py", "defines no run_case or run"), ("missing.py", "not found")):
        sweep_file.write_text(f'name = "p"\nscenario = "models/scenarios/{name}"\n[grid]\ntilt_deg = [0.0]\n')
        with pytest.raises((ValueError, FileNotFoundError), match=msg):
            sw.run_sweep(sw.load_sweep(sweep_file), tmp_path / name, workers=1, quiet=True)
        assert not (tmp_path / name).exists()


def _csv(path):
    import csv
    with open(path) as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------------------------------- execution
def test_reference_sweep_physics(reference):
    out, rep = reference
    assert (rep.n_cases, rep.n_ok) == (6, 6)
    for r in _csv(out / "summary.csv"):
        # 1 µm white noise spread over a 640-sample Hann window adds ~1e-7 m: 1e-6 m absolute is ample
        assert float(r["amplitude_m"]) == pytest.approx(float(r["amplitude_analytic_m"]), abs=1e-6)
    # the noise sample proves each case used its own seed
    assert len({r["noise_first_m"] for r in _csv(out / "summary.csv")}) == 6


@pytest.mark.slow      # ≈ 1.2 s: run in CI's selection
def test_random_sweep_plots(reference, tmp_path):
    out, _ = reference
    s = small_sweep()
    rows = sw.summary_rows(s, out_dir=out)
    fig = sw.plot_distribution(s, rows, "amplitude_m")
    cdf_lines = fig.axes[1].get_lines()
    assert len(cdf_lines) == 3  # one CDF per drive frequency (grid group) over its 2 damping draws
    assert all(line.get_ydata()[-1] == 1.0 for line in cdf_lines)  # an empirical CDF ends at 1
    assert (out / "distribution.csv").is_file()
    # statistics per group: 101 values 0..100 → p05 = 5, p50 = 50, p95 = 95 (linear interpolation), mean 50
    fake = [{"status": "ok", "f_drive_hz": 10.0, "zeta": 0.1, "amplitude_m": float(k)} for k in range(101)]
    (d,) = sw.distribution_rows(s, fake, ["amplitude_m"])
    assert (d["group"], d["n"], d["p05"], d["p50"], d["p95"], d["mean"]) == ("f_drive_hz=10", 101, 5, 50, 95, 50)
    assert d["std"] == pytest.approx(math.sqrt(101 * 102 / 12))  # sample std of 0..N: sqrt((N+1)(N+2)/12)
    paths = sw.write_plot_files(s, tmp_path, rows, metrics=["amplitude_m"])
    assert {p.name for p in paths} == {"amplitude_m_vs.png", "amplitude_m_dist.png"}
    assert all(p.stat().st_size > 1000 for p in paths)


@pytest.mark.slow      # ≈ 5 s under load: outside the default suite's budget, run in CI's selection
def test_interrupted_sweep_resumes_to_the_same_table(reference, tmp_path):
    ref_out, _ = reference
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(small_sweep(), tmp_path, workers=2, quiet=True, on_case_done=interrupt_after(3),
                     write_plots=False)
    first = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in (tmp_path / "cases").glob("*.json")}
    assert len(first) == 3
    rep = sw.run_sweep(small_sweep(), tmp_path, workers=2, quiet=True, write_plots=False)
    assert (rep.n_skipped, rep.n_run, rep.n_ok) == (3, 3, 6)
    assert all((tmp_path / "cases" / n).stat().st_mtime_ns == m for n, (_, m) in first.items())  # not re-run
    assert _table(tmp_path) == _table(ref_out)


@pytest.mark.slow      # ≈ 6 s under load: outside the default suite's budget, run in CI's selection
def test_killed_worker_does_not_lose_the_sweep(reference, tmp_path):
    ref_rows = {r["f_drive_hz"] + r["draw"]: r for r in _csv(reference[0] / "summary.csv")}
    marker = tmp_path / "died"
    lists = {"fault": ["none-a", "exit-once", "none-b"], "marker": [str(marker)] * 3}
    s = sw.sweep_from_dict({"name": "k", "runner": FAULTY, "seed": 7,
                            "base": {"f_n_hz": 20.0, "noise_m": 1e-6},
                            "grid": {"f_drive_hz": [10.0, 18.0, 26.0]},
                            "list": lists, "random": {"n": 1, "zeta": {"dist": "uniform", "low": 0.1, "high": 0.3}}})
    rep = sw.run_sweep(s, tmp_path / "out", workers=2, quiet=True, write_plots=False)
    assert marker.exists()  # a worker really died
    assert rep.n_ok == rep.n_cases == 9
    recs = sw.load_records(tmp_path / "out")
    assert sorted(r["attempts"] for r in recs.values() if r["params"]["fault"] == "exit-once")[-1] == 2
    # the retried cases give what an undisturbed worker gives (same seeds: draw 0 of the same root seed)
    for r in _csv(tmp_path / "out" / "summary.csv"):
        assert r["amplitude_analytic_m"] == ref_rows[r["f_drive_hz"] + "0"]["amplitude_analytic_m"]


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_failing_and_crashing_cases_are_recorded_and_the_rest_finish(tmp_path):
    s = sw.sweep_from_dict({"name": "f", "runner": FAULTY, "seed": 1, "base": {"f_n_hz": 20.0, "zeta": 0.2},
                            "list": {"f_drive_hz": [10.0, 12.0, 14.0, 16.0],
                                     "fault": ["", "raise", "exit-always", ""]}})
    rep = sw.run_sweep(s, tmp_path, workers=2, quiet=True, write_plots=False, max_attempts=1)
    assert (rep.n_ok, rep.n_failed, rep.n_crashed) == (2, 1, 1)
    rows = {r["f_drive_hz"]: r for r in _csv(tmp_path / "summary.csv")}
    assert rows["12.0"]["status"] == "failed" and "RuntimeError: injected failure" in rows["12.0"]["error"]
    assert rows["14.0"]["status"] == "crashed" and "worker process died" in rows["14.0"]["error"]
    assert rows["16.0"]["status"] == "ok" and float(rows["16.0"]["amplitude_m"]) > 0
    rec = json.loads(sw.case_path(tmp_path, rows["12.0"]["case_id"]).read_text())
    assert "Traceback" in rec["traceback"]
    again = sw.run_sweep(s, tmp_path, workers=2, quiet=True, write_plots=False)
    assert again.n_run == 0  # failures are finished cases too, unless asked to retry


@pytest.mark.slow      # ≈ 2 s (subprocess sweeps): outside the default suite's budget, run in CI's selection
def test_cli_json_and_errors(tmp_path, capsys):
    from gearbox_mbs.cli import main
    f = tmp_path / "s.toml"
    f.write_text('name = "c"\nrunner = "gearbox_mbs.workflows.sweep_runners:oscillator_case"\n[base]\nf_n_hz = 20.0\n'
                 '[grid]\nf_drive_hz = [19.0, 21.0]\n')
    assert main(["sweep", str(f), "--list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert listed["n_cases"] == 2
    assert main(["sweep", str(f), "--workers", "1", "--out", str(tmp_path / "o"), "--json", "--no-plots"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert (res["n_ok"], res["executor"]) == (2, "local")
    assert main(["sweep", str(f), "--list", "--json", "--set", "f_n_hz=25.0", "--set", "label=x y"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert {c["id"] for c in again["cases"]}.isdisjoint(c["id"] for c in listed["cases"])  # new parameters
    assert main(["sweep", str(f), "--list", "--set", "f_drive_hz=3"]) == 2  # a swept parameter
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    f.write_text('name = "c"\nseed = -1\n')
    assert main(["sweep", str(f)]) == 2
    assert "seed = -1 is invalid" in capsys.readouterr().err


def test_unimportable_runner_is_a_failed_case_not_a_crash():
    rec = sw.execute_case("nope.module:fn", {"x": 1}, 0, "abc", None, None)
    assert rec["status"] == "failed" and "cannot be imported" in rec["error"]
    rec = sw.execute_case("gearbox_mbs.workflows.sweep_runners:oscillator_case", {"f_drive_hz": 1.0}, 0, "abc", None, None)
    assert rec["status"] == "failed" and "f_n_hz" in rec["error"]  # the runner's ParameterError, one line


@pytest.mark.slow
def test_killed_sweep_process_resumes(tmp_path):
    """SIGKILL the whole ``gearbox-mbs sweep`` process part-way; the re-run finishes with the same table."""
    sweep_file = tmp_path / "small.py"
    sweep_file.write_text(
        "import sys\nsys.path.insert(0, %r)\nfrom helpers import small_sweep\n"
        "s = small_sweep(steps_per_period=1024)\n"  # slower cases so that the kill lands part-way
        "SWEEP = {'name': s.name, 'runner': s.runner, 'seed': s.seed, 'base': s.base, 'grid': s.grid,\n"
        "         'random': {'n': s.n_random, **s.random}}\n" % str(TESTS_DIR))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    cmd = [sys.executable, "-m", "gearbox_mbs", "sweep", str(sweep_file), "--out", str(out), "--workers", "2",
           "--quiet", "--no-plots"]
    p = subprocess.Popen(cmd, env=env, start_new_session=True)
    t0 = time.monotonic()
    while len(list((out / "cases").glob("*.json"))) < 1 and p.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)  # the sweep process and its pool workers
    p.wait()
    n_first = len(list((out / "cases").glob("*.json")))
    assert 1 <= n_first < 6
    assert subprocess.run(cmd, env=env).returncode == 0
    rows = _csv(out / "summary.csv")
    assert {r["status"] for r in rows} == {"ok"} and len(rows) == 6
    sw.run_sweep(small_sweep(steps_per_period=1024), tmp_path / "ref", workers=2, quiet=True, write_plots=False)
    assert (out / "summary.csv").read_text() == (tmp_path / "ref" / "summary.csv").read_text()


def test_scenario_entry_point_styles(tmp_path):
    """``run(**overrides)`` keyword style; dict-of-arrays and ``.save(path)`` returns; a failed status raises."""
    from gearbox_mbs.workflows.sweep_runners import run_scenario_case
    helper = str(TESTS_DIR)
    (tmp_path / "kw.py").write_text(
        f"import sys\nsys.path.insert(0, {helper!r})\nfrom helpers import synthetic_results\n"
        "from gearbox_mbs.io import load_npz\n"
        "def run(tilt_deg=0.0, *, out, status='ok'):\n"
        "    synthetic_results(out, 200.0, 500.0 + tilt_deg, 400.0, (1.0, 0.0, 0.0), 1e-6, 1e3)\n"
        "    a, m = load_npz(out)\n"
        "    return {**a, 'metadata': {**m, 'status': status}}\n")
    (tmp_path / "obj.py").write_text(
        f"import sys\nsys.path.insert(0, {helper!r})\nfrom helpers import synthetic_results\n"
        "class R:\n"
        "    def save(self, path):\n"
        "        synthetic_results(path, 200.0, 700.0, 400.0, (0.0, 2.0, 0.0), 1e-6, 1e3)\n"
        "def run_case(params, seed):\n"
        "    return R()\n")
    m = run_scenario_case({"scenario": "kw.py", "tilt_deg": 100.0}, 0, workdir=tmp_path / "a", sweep_dir=tmp_path)
    assert m["mesh_force_amp_L_n"] == pytest.approx(600.0, rel=1e-3) and m["mesh_frequency_hz"] == 200.0
    m = run_scenario_case({"scenario": "obj.py", "x": 1}, 0, workdir=tmp_path / "b", sweep_dir=tmp_path)
    assert m["mesh_force_amp_L_n"] == pytest.approx(700.0, rel=1e-3)
    assert m["housing_acc_amp_ms2"] == pytest.approx(2.0, rel=1e-3)
    with pytest.raises(ValueError, match=r"does not accept the swept parameters \['speed_rpm'\]"):
        run_scenario_case({"scenario": "kw.py", "speed_rpm": 300.0}, 0, workdir=tmp_path / "c", sweep_dir=tmp_path)
    with pytest.raises(RuntimeError, match="status 'failed'"):
        run_scenario_case({"scenario": "kw.py", "status": "failed"}, 0, workdir=tmp_path / "d", sweep_dir=tmp_path)


def test_standard_deviation_parameters():
    from gearbox_mbs.workflows.sweep_runners import standard_deviations
    p = {"tilt_deg": 0.03, "tilt_half": "R", "eccentricity_m": 2e-4, "crowning_m": 2e-5, "speed_rpm": 300.0}
    devs = standard_deviations(p)
    assert p == {"speed_rpm": 300.0}  # the deviation keys are consumed, the rest is left for the Scenario
    tilt, ecc, *crown = devs
    # defaults of the seed study (gearbox_mbs.catalog.gearboxes.seed002_deviations.SEED_DEVIATIONS): output gear, tilt turning with it
    assert (tilt.gear, tilt.half, tilt.tilt_in_plane, tilt.tilt_rotating) == (
        "gear", "R", pytest.approx(0.03 * math.pi / 180), True)
    assert (ecc.gear, ecc.half, ecc.eccentricity) == ("gear", "L", 2e-4)
    assert sorted(d.half for d in crown) == ["L", "R"] and all(d.crowning == 2e-5 for d in crown)
    assert standard_deviations({"tilt_deg": 0.0, "crowning_m": 0.0}) == ()
    with pytest.raises(ValueError, match="tilt_plane"):
        standard_deviations({"tilt_deg": 0.01, "tilt_plane": "sideways"})


@pytest.mark.slow
def test_baseline_scenario_through_the_sweep(tmp_path):
    """The real Exudyn baseline (test level, rigid housing) through the default adapter: tilt 0 and 0.03°."""
    pytest.importorskip("exudyn")
    (tmp_path / "s.toml").write_text(
        'name = "b"\nscenario = "baseline"\nseed = 1\n'
        '[base]\nlevel = "test"\nhousing = "rigid"\n[grid]\ntilt_deg = [0.0, 0.03]\n')
    rep = sw.run_sweep(sw.load_sweep(tmp_path / "s.toml"), tmp_path / "out", workers=2, quiet=True,
                       write_plots=False)
    assert rep.n_ok == 2, [r["error"] for r in sw.load_records(tmp_path / "out").values()]
    r0, r1 = (sw.load_records(tmp_path / "out")[c.id]["metrics"] for c in sw.load_sweep(tmp_path / "s.toml").cases())
    from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
    z1 = 25  # pinion teeth of the seed 002/003 gearbox
    assert r0["mesh_frequency_hz"] == pytest.approx(seed.SPEED_RPM / 60 * z1, rel=1e-9)
    assert r0["housing_acc_amp_ms2"] is None  # rigid housing: no housing channels (null in the record)
    # the tilt reaches the mesh: the left-half mesh-force line moves by more than 1 %
    assert abs(r1["mesh_force_amp_L_n"] / r0["mesh_force_amp_L_n"] - 1) > 0.01
