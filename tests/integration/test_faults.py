"""Bad input, faults and interruptions over every command and the Python API: one clear line (option or field,
value, valid range), exit 2, no traceback, nothing written, inputs untouched; scripts that fail name their
file:line; Ctrl-C keeps what was computed; killed sweeps, basins and studies resume to the result of an
uninterrupted run; damaged checkpoints are rebuilt with a notice.

The references are independent of the code under test: the refused values and ranges are those the options'
help states (or the physics: zero torque gives no low-load stiffness), the expected file:line are the lines of
the scripts written here, and a resumed run is compared with an uninterrupted run of the same command.
"""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.errors import ParameterError
from helpers import REPO

COARSE_MESH = REPO / "gearbox_mbs" / "catalog" / "meshes" / "housing_coarse.msh"
GEARS = ["--z1", "25", "--z2", "80", "--mn", "0.01", "--beta-deg", "30"]
CLI = [sys.executable, "-m", "gearbox_mbs"]

# --- the small input files the adversarial cases refer to -----------------------------------------------

SCRIPTS = {
    "mine.py": "from gearbox_mbs.catalog.scenarios.baseline import gearbox, scenario\n",
    "badsyn.py": "def scenario(level):\n    return (\n",                       # syntax error: line 2
    "badimp.py": "import math\nimport no_such_module_here\n",                  # bad import: line 2
    "badexc.py": "def scenario(level):\n    raise RuntimeError('boom')\n\n\ndef gearbox(level):\n    return 1\n",
    "badgb.py": ("from gearbox_mbs.catalog.scenarios.baseline import scenario\n\n\ndef gearbox(level):\n"
                 "    return {}['no-such-key']\n"),                          # KeyError on line 5
    "noentry.py": "X = 1\n",
    "wrongtype.py": "def scenario(level):\n    return {'t_end': 1}\n\n\ndef gearbox(level):\n    return None\n",
    "osc.toml": ('name = "osc"\nrunner = "gearbox_mbs.workflows.sweep_runners:oscillator_case"\n[base]\nf_n_hz = 10.0\n'
                 '[grid]\nf_drive_hz = [5.0, 8.0]\n'),
    "unknown_base.toml": ('name = "u"\nscenario = "baseline"\n[base]\nlevel = "test"\ntilt_dge = 0.01\n'
                          '[grid]\nspeed_rpm = [600.0]\n'),
    "badhousing.toml": 'name = "h"\nscenario = "baseline"\n[base]\nhousing = "rigd"\n[grid]\ntilt_deg = [0.0]\n',
    "badlevel.toml": 'name = "l"\nscenario = "baseline"\n[base]\nlevel = "tset"\n[grid]\ntilt_deg = [0.0]\n',
    "badscen.toml": 'name = "s"\nscenario = "badexc.py"\n[grid]\ntilt_deg = [0.0]\n',
    "sbad.py": "import no_such_module_here\n",
    "badtoml.toml": 'name = "x"\n[base\n',
    "notes.txt": "my notes, not a results file\n",
    "foreign.txt": "not a checkpoint\n",
    "empty.msh": "",
    "a.toml": "x = 1\n",
}


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}


@pytest.fixture
def inputs(tmp_path, monkeypatch):
    """An empty working folder holding only the input files above (and a folder ``adir``)."""
    for name, text in SCRIPTS.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "adir").mkdir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GEARBOX_MBS_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path


def _one_line_error(capsys, argv) -> str:
    try:
        code = main(argv)
    except SystemExit as stop:      # argparse's own usage errors exit (2) from inside main
        code = stop.code
    cap = capsys.readouterr()
    assert code == 2, (code, cap.err)
    assert cap.out == "", cap.out
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in cap.err, cap.err
    assert lines[0].startswith(f"gearbox-mbs {argv[0]}: error: ") or lines[0].startswith("gearbox-mbs: error:"), lines
    return lines[0]


# (argv, substrings the one line must hold: the option or field with the value, and the valid range or reason)
ADVERSARIAL = [
    # stiffness / geometry / report: gear pair and load options
    (["stiffness", *GEARS, "--torque", "0"], ["--torque = 0.0", "(0, 1e+09] N·m"]),
    (["stiffness", *GEARS, "--torque", "-5"], ["--torque = -5.0", "(0, 1e+09]"]),
    (["stiffness", *GEARS, "--torque", "nan"], ["--torque = nan", "finite"]),
    (["stiffness", "--z1", "25.5", *GEARS[2:]], ["--z1 = 25.5", "[5, 2000]"]),
    (["stiffness", *GEARS[:4], "--mn", "-0.01", *GEARS[6:]], ["--mn = -0.01", "[0.0001, 0.2] m"]),
    (["stiffness", *GEARS, "--face-width", "0"], ["--face-width = 0.0", "m"]),
    (["stiffness", *GEARS, "--center-distance", "0.01"], ["--center-distance = 0.01", "too small to mesh"]),
    (["stiffness", *GEARS, "--x1", "5"], ["--x1 = 5.0", "[-1.5, 2]"]),
    (["stiffness", *GEARS, "--alpha-n-deg", "5"], ["--alpha-n-deg = 5.0", "[10, 35] deg"]),
    (["geometry", *GEARS, "--speed-rpm", "-1"], ["--speed-rpm = -1.0", "(0, 1e+06] 1/min"]),
    (["geometry", *GEARS[:6], "--beta-deg", "45"], ["--beta-deg = 45.0", "[0, 45) deg"]),
    (["geometry", "--z1", "25", "--z2", "3", *GEARS[4:]], ["--z2 = 3", "[5, 2000]"]),
    (["geometry", *GEARS, "--rack", "E"], ["--rack", "'E'", "'A', 'B', 'C', 'D'"]),
    (["report", "--output-torque", "-5"], ["--output-torque = -5.0", "(0, 1e+09] N·m"]),
    (["report", "--output-torque", "0"], ["--output-torque = 0.0", "(0, 1e+09]"]),
    (["report", "--speed-rpm", "0"], ["--speed-rpm = 0.0", "(0, 1e+06] 1/min"]),
    (["report", "--speed-rpm", "inf"], ["--speed-rpm = inf", "finite"]),
    # frc: options of the other model, numeric ranges, outputs
    (["frc", "--model", "pair", "--zeta", "1.9"], ["--zeta = 1.9", "--model sdof", "--xi"]),
    (["frc", "--model", "sdof", "--xi", "0.1"], ["--xi = 0.1", "--model pair", "--zeta"]),
    (["frc", "--model", "sdof", "--mass-ratio", "2"], ["--mass-ratio = 2.0", "--model pair"]),
    (["frc", "--model", "sdof", "--load-path", "symmetric"], ["--load-path = 'symmetric'", "--model pair"]),
    (["frc", "--model", "pair", "--backlash", "2"], ["--backlash = 2.0", "--model sdof"]),
    (["frc", "--harmonics", "0"], ["--harmonics = 0", "[1, 100]"]),
    (["frc", "--omega-min", "-1"], ["--omega-min = -1.0", "(0, inf)"]),
    (["frc", "--omega-max", "0.1"], ["--omega-max = 0.1", "(0.3, inf)"]),
    (["frc", "--max-domega", "2"], ["--max-domega = 2.0", "(0, 1]"]),
    (["frc", "--rk-points", "1"], ["--rk-points = 1", "[2, 10000]"]),
    (["frc", "--rk-periods", "0"], ["--rk-periods = 0", "[1, 100000]"]),
    (["frc", "--n-time", "3"], ["--n-time = 3", "[24, 65536]"]),
    (["frc", "--model", "sdof", "--zeta", "-1"], ["--zeta = -1.0", "[0, 2]"]),
    (["frc", "--model", "pair", "--mass-ratio", "-1"], ["--mass-ratio = -1.0", "(0, 1000]"]),
    (["frc", "--plot", "adir"], ["--plot is a folder"]),
    # bifurcation / basin
    (["bifurcation", "--keep", "400", "--periods", "400"], ["--keep = 400", "[32, 200]", "transient"]),
    (["bifurcation", "--periods", "40", "--keep", "32"], ["--periods = 40", "[64, inf]"]),
    (["bifurcation", "--num", "0"], ["--num = 0", "[1, 100000]"]),
    (["bifurcation", "--parameter", "speed", "--start", "0"], ["--start = 0.0", "(0, 100000] r/min"]),
    (["bifurcation", "--parameter", "eps", "--stop", "1"], ["--stop = 1.0", "[0, 1)"]),
    (["bifurcation", "--steps", "2"], ["--steps = 2", "[4, 100000]"]),
    (["bifurcation", "--speed-rpm", "-5"], ["--speed-rpm = -5.0", "r/min"]),
    (["bifurcation", "--power-kw", "-1"], ["--power-kw = -1.0", "kW"]),
    (["bifurcation", "--parameter", "speed", "--speed-rpm", "5000"], ["--speed-rpm = 5000.0", "swept parameter"]),
    (["bifurcation", "--parameter", "power", "--power-kw", "2000"], ["--power-kw = 2000.0", "swept parameter"]),
    (["basin", "--plane", "speed-power", "--speed-rpm", "5000"], ["--speed-rpm = 5000.0", "axis of --plane"]),
    (["basin", "--plane", "power-damping", "--zeta", "0.1"], ["--zeta = 0.1", "axis of --plane power-damping"]),
    (["basin", "--grid", "0"], ["--grid = 0", "[1, 4000]"]),
    (["basin", "--zeta", "-1"], ["--zeta = -1.0", "[0, 2]"]),
    (["basin", "--periods", "5"], ["--periods = 5"]),
    (["basin", "--steps", "1"], ["--steps = 1", "[4, 100000]"]),
    (["basin", "--tol", "0"], ["--tol = 0.0", "(0, inf)"]),
    (["basin", "--seed", "-1"], ["--seed = -1", "[0, inf]"]),
    (["basin", "--speed-rpm", "0"], ["--speed-rpm = 0.0", "r/min"]),
    (["basin", "--random", "speed", "--speed-rpm", "5"], ["--speed-rpm = 5.0", "--random speed"]),
    (["basin", "--checkpoint", "foreign.txt"], ["--checkpoint = 'foreign.txt'", "not a checkpoint"]),
    (["basin", "--out", "m.npz", "--plot", "m.npz"], ["--plot = 'm.npz'", "also given as --out"]),
    # housing
    (["housing", "--modes", "0"], ["--modes = 0", "[1, 500]"]),
    (["housing", "--n-freq", "0"], ["--n-freq = 0", "[1, 100]"]),
    (["housing", "--length-unit-m", "0"], ["--length-unit-m = 0.0", "(0, inf) m"]),
    (["housing", "--seat-sets", ","], ["--seat-sets = ','", "at least one"]),
    (["housing", "--mesh", "empty.msh"], ["--mesh = 'empty.msh'", "empty file"]),
    (["housing", "--mesh", "nope.msh"], ["mesh file not found: nope.msh"]),
    (["housing", "--mesh", "COARSE", "--length-unit-m", "1000"], ["--length-unit-m = 1000.0", "0.02–50 m"]),
    (["housing", "--mesh", "COARSE", "--vtu", "COARSE"], ["--vtu = ", "is the input file"]),
    # run
    (["run", "nope"], ["scenario = 'nope'", "bundled scenario", "baseline"]),
    (["run", "a.toml"], ["scenario = 'a.toml'", "sweep definition", "gearbox-mbs sweep a.toml"]),
    (["run", "baseline", "--t-end", "-1"], ["--t-end = -1.0", "(0, 10000] s"]),
    (["run", "baseline", "--t-end", "nan"], ["--t-end = nan", "finite"]),
    (["run", "baseline", "--level", "test", "--t-end", "10000"], ["--t-end = 10000.0", "steps", "GB", "--force"]),
    (["run", "baseline", "--level", "tset"], ["--level = 'tset'", "'test'"]),
    (["run", "baseline", "--housing", "rigid", "--housing-element", "tet4"], ["--housing-element = 'tet4'", "rigid"]),
    (["run", "mine.py", "--out", "mine.py"], ["--out = 'mine.py'", "is the input file"]),
    (["run", "baseline", "--out", "adir"], ["--out is a folder"]),
    (["run", "baseline", "--out", "notes.txt"], ["--out = 'notes.txt'", "not an .npz file"]),
    (["run", "badsyn.py"], ["badsyn.py:2", "SyntaxError"]),
    (["run", "badimp.py"], ["badimp.py:2", "ModuleNotFoundError", "no_such_module_here"]),
    (["run", "badexc.py"], ["badexc.py:2", "scenario() failed", "RuntimeError: boom"]),
    (["run", "badgb.py"], ["badgb.py:5", "gearbox() failed", "KeyError"]),
    (["run", "noentry.py"], ["noentry.py", "defines neither scenario(level)"]),
    (["run", "wrongtype.py"], ["wrongtype.py", "returned a dict, not a Scenario"]),
    # modes / campbell / harmonic (the frequency domain of a scenario)
    (["modes", "baseline", "--n", "0"], ["--n = 0", "[1, 500]"]),
    (["modes", "badexc.py"], ["badexc.py:2", "RuntimeError: boom"]),
    (["modes", "baseline", "--level", "tset"], ["--level = 'tset'", "'test'"]),
    (["modes", "baseline", "--level", "test", "--points-per-cycle", "4"], ["--points-per-cycle = 4", "[8, 8192]"]),
    (["campbell", "baseline", "--speed-max-rpm", "0"], ["--speed-max-rpm = 0.0", "(0, 100000] r/min"]),
    (["campbell", "baseline", "--speed-max-rpm", "3000", "--speeds", "1"], ["--speeds = 1", "[2, 1000]"]),
    (["harmonic", "baseline", "--speed-min-rpm", "300", "--speed-max-rpm", "100"], ["--speed-max-rpm = 100.0",
                                                                                      "--speed-min-rpm = 300.0"]),
    (["harmonic", "baseline", "--speed-min-rpm", "100", "--speed-max-rpm", "300", "--plot", "p.png", "--map",
      "p.png"], ["--map = 'p.png'", "also given as --plot"]),
    # study
    (["study", "--cases", "nope"], ["--cases = 'nope'", "perfect"]),
    (["study", "--workers", "0"], ["--workers = 0", "[1, 64]"]),
    (["study", "--t-end", "-1"], ["--t-end = -1.0", "(0, 100] s"]),
    (["study", "--level", "test", "--t-end", "0.03"], ["--t-end = 0.03", "steady window"]),
    (["study", "--out", "notes.txt"], ["--out = 'notes.txt'", "is a file"]),
    (["study", "--housing", "rigid", "--housing-element", "tet4"], ["--housing-element = 'tet4'", "rigid"]),
    # sweep
    (["sweep", "osc.toml", "--set", "y=[1,", "--list"], ["--set y = '[1,'", "not a TOML value"]),
    (["sweep", "osc.toml", "--set", "y", "--list"], ["--set = 'y'", "KEY=VALUE"]),
    (["sweep", "osc.toml", "--set", "f_drive_hz=3", "--list"], ["--set = 'f_drive_hz=3'", "varied"]),
    (["sweep", "osc.toml", "--set", "y=nan", "--list"], ["base.y = nan", "finite"]),
    (["sweep", "osc.toml", "--workers", "0"], ["--workers = 0", "[1, 4096]"]),
    (["sweep", "osc.toml", "--max-attempts", "0"], ["--max-attempts = 0", "[1, 100]"]),
    (["sweep", "osc.toml", "--out", "notes.txt"], ["--out = 'notes.txt'", "is a file"]),
    (["sweep", "unknown_base.toml"], ["parameters = ['tilt_dge']", "tilt_deg"]),
    (["sweep", "badhousing.toml"], ["housing = 'rigd'", "'rigid'"]),
    (["sweep", "badlevel.toml"], ["level = 'tset'", "'test'"]),
    (["sweep", "badscen.toml"], ["badexc.py:2", "RuntimeError: boom"]),
    (["sweep", "sbad.py"], ["sbad.py:1", "ModuleNotFoundError"]),
    (["sweep", "badtoml.toml"], ["badtoml.toml", "invalid TOML", "line 2"]),
    (["sweep", "nofile.toml"], ["sweep file not found: nofile.toml"]),
    # validate
    (["validate", "--cases", "nope"], ["--cases = 'nope'", "unknown case name"]),
    (["validate", "--out", "notes.txt"], ["--out = 'notes.txt'", "not a directory"]),
]


@pytest.mark.parametrize("argv, parts", ADVERSARIAL, ids=[" ".join(a)[:60] for a, _ in ADVERSARIAL])
def test_bad_input_is_one_line_and_writes_nothing(inputs, capsys, argv, parts):
    if "COARSE" in argv:
        shutil.copy(COARSE_MESH, inputs / "coarse.msh")
        argv = ["coarse.msh" if a == "COARSE" else a for a in argv]
        parts = [p.replace("COARSE", "coarse.msh") for p in parts]
    before = _snapshot(inputs)
    line = _one_line_error(capsys, argv)
    for part in parts:
        assert part in line, (part, line)
    assert "np.float64" not in line and "np.int64" not in line
    after = _snapshot(inputs)
    # nothing written, no input changed (the cache folder may hold compiled kernels: not an output)
    assert {k: v for k, v in after.items() if not k.startswith("cache")} == before


def test_at_least_80_adversarial_cases_over_every_command():
    from gearbox_mbs.cli import COMMANDS
    assert len(ADVERSARIAL) >= 80
    covered = {a[0] for a, _ in ADVERSARIAL}
    # spectrum, compare and ste have their own tests (test_input_errors_and_outputs.py, test_compare.py,
    # test_cli_ste.py)
    assert set(COMMANDS) - covered <= {"spectrum", "compare", "ste"}


# --- the Python API: wrong types are one-line ParameterErrors naming the field --------------------------

def _gearbox_and_scenario():
    from gearbox_mbs.catalog.scenarios import baseline
    return baseline.gearbox("test"), baseline.scenario("test")


def _api_cases():
    from gearbox_mbs.post.results import Results
    from gearbox_mbs.inputs.scenario import Scenario
    from gearbox_mbs.inputs.solver import SolverSettings
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.workflows.study import StudySettings, run_study
    gb, sc = _gearbox_and_scenario()
    return [
        ("t_end", lambda: Simulation(gb, sc, t_end="1")),
        ("t_end", lambda: Simulation(gb, sc, t_end=-0.1)),
        ("quiet", lambda: Simulation(gb, sc, quiet="no")),
        ("housing", lambda: Simulation(gb, sc, housing=3)),
        ("output", lambda: Simulation(gb, sc, output=2)),
        ("solver", lambda: Simulation(gb, sc, solver="fast")),
        ("gearbox", lambda: Simulation("seed002", sc)),
        ("formulation", lambda: Simulation(gb, sc, formulation="exact")),
        ("modified_newton", lambda: SolverSettings(modified_newton="no")),
        ("jacobian_every_step", lambda: SolverSettings(jacobian_every_step=1)),
        ("adaptive_step", lambda: SolverSettings(adaptive_step=None)),
        ("compiled", lambda: SolverSettings(compiled="yes")),
        ("steps_per_mesh", lambda: SolverSettings(steps_per_mesh=np.float64(40.5))),
        ("t_end", lambda: Scenario(t_end="1.5")),
        ("speed_rpm", lambda: Scenario(speed_rpm=np.float64(-600.0))),
        ("status", lambda: Results(time=np.zeros(2), channels={}, status="done")),
        ("level", lambda: StudySettings(level=["test"])),
        ("settings", lambda: run_study("perfect", {"level": "test"}, "out")),
    ]


@pytest.mark.parametrize("i", range(18))
def test_api_wrong_types_name_the_field_in_one_line(i, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    field, call = _api_cases()[i]
    with pytest.raises(ParameterError) as err:
        call()
    msg = str(err.value)
    assert err.value.field == field and msg.startswith(f"{field} = ") and "\n" not in msg
    assert "np.float64" not in msg         # numpy scalars are shown as plain numbers
    assert list(tmp_path.iterdir()) == []


def test_solver_settings_accept_numpy_bools():
    from gearbox_mbs.inputs.solver import SolverSettings
    s = SolverSettings(modified_newton=np.False_)
    assert s.modified_newton is False


# --- data loss ---------------------------------------------------------------------------------------

def test_unwritable_output_folder_is_refused_before_the_model_is_built(inputs, capsys, monkeypatch):
    import tempfile

    from gearbox_mbs.simulation import Simulation
    built = []
    monkeypatch.setattr(Simulation, "build", lambda self: built.append(1))
    (inputs / "locked").mkdir()
    real = tempfile.mkstemp

    def mkstemp(*a, dir=None, **kw):      # the folder refuses new files (as a read-only mount would)
        if dir is not None and Path(dir).resolve() == (inputs / "locked").resolve():
            raise PermissionError(13, "Permission denied")
        return real(*a, dir=dir, **kw)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    line = _one_line_error(capsys, ["run", "baseline", "--level", "test", "--out", "locked/x.npz"])
    assert "--out = 'locked/x.npz'" in line and "cannot be written" in line and "Permission denied" in line
    assert built == [] and list((inputs / "locked").iterdir()) == []


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder_is_refused_before_the_run(inputs, capsys):
    ro = inputs / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        line = _one_line_error(capsys, ["run", "baseline", "--level", "test", "--t-end", "0.01", "--out", "ro/x.npz"])
    finally:
        ro.chmod(0o755)
    assert "cannot be written" in line


def test_sweep_refuses_a_folder_holding_another_sweep(inputs, capsys):
    out = inputs / "other"
    out.mkdir()
    (out / "sweep.json").write_text(json.dumps({"name": "tilt", "runner": "gearbox_mbs.workflows.sweep_runners:"
                                                "run_scenario_case", "scenario": "baseline"}))
    (out / "summary.csv").write_text("case_id,status\nabc,ok\n")
    before = _snapshot(out)
    line = _one_line_error(capsys, ["sweep", "osc.toml", "--out", "other"])
    assert "--out = 'other'" in line and "holds another sweep" in line and "name 'tilt'" in line
    assert _snapshot(out) == before


def test_sweep_refuses_a_folder_with_sweep_files_but_no_sweep_json(inputs, capsys):
    (inputs / "half").mkdir()
    (inputs / "half" / "summary.csv").write_text("mine\n")
    line = _one_line_error(capsys, ["sweep", "osc.toml", "--out", "half"])
    assert "holds summary.csv but no sweep.json" in line
    assert (inputs / "half" / "summary.csv").read_text() == "mine\n"


@pytest.mark.parametrize("command", [["sweep", "osc.toml", "--workers", "1"], ["study", "--level", "test"]])
def test_a_folder_in_use_is_refused(inputs, capsys, command):
    from gearbox_mbs.io import FolderLock
    # the lock another process would hold (flock locks belong to an open file description: a second open in
    # this process conflicts as a second process does)
    with FolderLock(inputs / "busy", "--out"):
        line = _one_line_error(capsys, [*command, "--out", "busy"])
    assert "--out = 'busy'" in line and "is in use: another process" in line
    assert list((inputs / "busy").iterdir()) == []       # the lock is on the folder: no file in it


def test_cache_path_that_is_a_file_is_refused_before_the_reduction(inputs, capsys, monkeypatch):
    from gearbox_mbs.fem import housing
    reduced = []
    monkeypatch.setattr(housing, "reduce_housing", lambda *a, **k: reduced.append(1))
    (inputs / "cachefile").write_text("x")
    monkeypatch.setenv("GEARBOX_MBS_CACHE_DIR", str(inputs / "cachefile"))
    line = _one_line_error(capsys, ["housing", "--element", "tet4"])
    assert "cache folder" in line and "is a file" in line and "--cache-dir" in line
    assert reduced == [] and (inputs / "cachefile").read_text() == "x"


# --- silent acceptance ---------------------------------------------------------------------------------

def _strict(text):
    def bad(token):
        raise AssertionError(f"non-strict JSON token {token}")
    return json.loads(text, parse_constant=bad)


@pytest.mark.slow
def test_sweep_json_stdout_is_one_object_when_cases_fail(inputs, capsys):
    (inputs / "f.toml").write_text('name = "f"\nrunner = "gearbox_mbs.workflows.sweep_runners:oscillator_case"\n'
                                   '[list]\nf_n_hz = [10.0, -1.0]\nf_drive_hz = [5.0, 5.0]\n')
    assert main(["sweep", "f.toml", "--workers", "1", "--json", "--no-plots", "--out", "o"]) == 1
    cap = capsys.readouterr()
    out = _strict(cap.out)            # exactly one JSON object: the failing case is reported on stderr
    assert (out["n_ok"], out["n_failed"]) == (1, 1)
    assert "failed: ParameterError: f_n_hz = -1.0" in cap.err


def test_nan_and_inf_metrics_fail_the_case_and_records_are_strict_json(tmp_path):
    from gearbox_mbs.workflows.sweep_execute import check_metrics
    from gearbox_mbs.io import save_json_atomic
    for bad in (float("nan"), float("inf"), np.float64("-inf")):
        with pytest.raises(ValueError, match="is not a finite number"):
            check_metrics({"a_m": bad})
    assert check_metrics({"a_m": None, "b": True, "c": 2}) == {"a_m": None, "b": 1.0, "c": 2.0}
    p = save_json_atomic(tmp_path / "r.json", {"x": float("nan"), "y": [np.float64("inf"), 1.0]})
    assert _strict(p.read_text()) == {"x": None, "y": [None, 1.0]}


def test_results_metadata_is_strict_json(tmp_path):
    from gearbox_mbs.post.results import Results
    p = Results(time=np.arange(3.0), channels={"speed.input": np.ones(3)},
                metadata={"housing_f1_hz": float("nan")}).save(tmp_path / "r.npz")
    with np.load(p) as f:
        assert _strict(str(f["metadata"]))["housing_f1_hz"] is None


def test_run_estimate_says_steps_memory_and_time_and_force_lifts_the_limit(monkeypatch):
    from gearbox_mbs.cli import run as run_cmd
    from gearbox_mbs.simulation import Simulation
    gb, sc = _gearbox_and_scenario()
    sim = Simulation(gb, sc, t_end=10000.0, quiet=True)
    est = run_cmd.estimate(sim)
    fm = sim.model.mesh_frequency            # 40 steps per mesh period (SolverSettings default)
    assert est["steps"] == round(10000.0 * fm * 40)
    # at least the stored coordinates and velocities: 16 bytes per solved DOF and step
    assert est["memory_bytes"] >= 16.0 * sim.model.n_solved * est["steps"]
    with pytest.raises(ParameterError, match="--force"):
        run_cmd.check_cost(est, force=False, quiet=True)
    run_cmd.check_cost(est, force=True, quiet=True)    # forced: no error


def test_spectrum_of_a_failed_run_says_so():
    from gearbox_mbs.post.results import Results
    t = np.arange(2000) / 1000.0
    r = Results(time=t, channels={"speed.input": np.sin(2 * np.pi * 50 * t)}, status="failed",
                metadata={"message": "Newton iteration did not converge"})
    with pytest.warns(RuntimeWarning, match="status 'failed' .*Newton"):
        spec = r.spectrum("speed.input")
    assert spec["status"] == "failed"


# --- unclear messages ------------------------------------------------------------------------------------

def test_numpy_values_read_as_plain_numbers():
    err = ParameterError("x", [np.float64(1.5), np.int64(3)], "bad")
    assert str(err) == "x = [1.5, 3] is invalid: bad"


@pytest.mark.parametrize("content, damaged, words", [
    (b"", True, "is empty (0 bytes)"), (b"hello", False, "not an .npz file"),
    (b"PK\x03\x04truncated", True, "damaged (truncated?)")])
def test_unreadable_npz_names_the_file(tmp_path, content, damaged, words):
    from gearbox_mbs.io import DamagedFileError, load_npz
    p = tmp_path / "f.npz"
    p.write_bytes(content)
    with pytest.raises(DamagedFileError) as err:
        load_npz(p)
    assert str(err.value).startswith(str(p)) and words in str(err.value) and err.value.damaged is damaged


def test_pickled_npz_is_named_not_loaded(tmp_path):
    from gearbox_mbs.io import DamagedFileError, load_npz
    p = tmp_path / "o.npz"
    np.savez(p, a=np.array([{"x": 1}], dtype=object))
    with pytest.raises(DamagedFileError, match="pickled .* never loads") as err:
        load_npz(p)
    assert "allow_pickle" not in str(err.value)


def test_warnings_are_one_line(capsys):
    import warnings

    from gearbox_mbs.cli import _install_warning_format
    old = warnings.showwarning
    try:
        _install_warning_format("run")
        warnings.warn("time step 0.0002 s gives 20.0 steps per mesh period\n(< 40): inaccurate", RuntimeWarning)
    finally:
        warnings.showwarning = old
    err = capsys.readouterr().err
    assert err == "gearbox-mbs run: warning: time step 0.0002 s gives 20.0 steps per mesh period (< 40): inaccurate\n"


def test_unexpected_error_is_one_line_with_a_report_file(inputs, capsys, monkeypatch):
    from gearbox_mbs.cli import geometry

    def broken(args):
        raise ZeroDivisionError("a bug")
    monkeypatch.setattr(geometry, "run", broken)
    assert main(["geometry", *GEARS]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unexpected ZeroDivisionError: a bug" in err[0] and "--debug" in err[0]
    report = Path(err[0].split("full report in ")[1].split(";")[0])
    assert "Traceback" in report.read_text() and "ZeroDivisionError: a bug" in report.read_text()
    with pytest.raises(ZeroDivisionError):
        main(["geometry", *GEARS, "--debug"])


# --- valid inputs that were refused -------------------------------------------------------------------

def test_report_on_an_ascii_terminal(tmp_path):
    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    r = subprocess.run([*CLI, "report"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Seed 002/003 herringbone gearbox ? pair" in r.stdout     # the em dash shown as ?


def test_sweep_file_name_with_a_space(inputs, capsys):
    (inputs / "my sweep.toml").write_text(SCRIPTS["osc.toml"].replace('name = "osc"\n', ""))
    assert main(["sweep", "my sweep.toml", "--list", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sweep"] == "my sweep"


def test_version(capsys):
    from gearbox_mbs import __version__
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"gearbox-mbs {__version__}\n"


# --- damaged checkpoints are rebuilt with a notice ---------------------------------------------------

@pytest.mark.slow
def test_damaged_sweep_record_runs_again(inputs, capsys):
    assert main(["sweep", "osc.toml", "--workers", "1", "--out", "o", "--no-plots", "--quiet"]) == 0
    first = (inputs / "o" / "summary.csv").read_text()
    rec = sorted((inputs / "o" / "cases").glob("*.json"))[0]
    rec.write_text(rec.read_text()[:40])              # truncated by a copy
    capsys.readouterr()
    assert main(["sweep", "osc.toml", "--workers", "1", "--out", "o", "--no-plots", "--quiet", "--json"]) == 0
    cap = capsys.readouterr()
    assert _strict(cap.out)["n_run"] == 1 and f"case record {Path('o', 'cases', rec.name)} is unreadable" in cap.err
    # the oscillator is deterministic: the table after the rerun is the first one
    assert (inputs / "o" / "summary.csv").read_text() == first


def test_damaged_basin_checkpoint_restarts_with_a_notice(inputs, capsys):
    (inputs / "ck.npz").write_bytes(b"PK\x03\x04 cut short")
    args = ["basin", "--grid", "3", "--periods", "40", "--steps", "16", "--backend", "numpy", "--quiet"]
    assert main([*args, "--checkpoint", "ck.npz", "--out", "a.npz", "--json"]) == 0
    cap = capsys.readouterr()
    assert "checkpoint ck.npz is a damaged" in cap.err and "starting the map afresh" in cap.err
    assert main([*args, "--out", "b.npz"]) == 0
    from gearbox_mbs.io import load_npz
    assert np.array_equal(load_npz("a.npz")[0]["codes"], load_npz("b.npz")[0]["codes"])


def test_study_reruns_a_truncated_results_file(tmp_path, capsys, monkeypatch):
    from gearbox_mbs.workflows import study
    from gearbox_mbs.workflows.study import StudySettings
    monkeypatch.chdir(tmp_path)
    (tmp_path / "perfect.npz").write_bytes(b"PK\x03\x04 cut short")
    assert study.finished(tmp_path / "perfect.npz", StudySettings(level="test", housing="rigid")) is False
    assert "perfect.npz is a damaged (truncated?) .npz archive" in capsys.readouterr().err
    (tmp_path / "perfect.npz").write_text("a text file")          # not ours: refused, kept
    with pytest.raises(ValueError, match="not a readable results file"):
        study.finished(tmp_path / "perfect.npz", StudySettings(level="test", housing="rigid"))


# --- interruptions: Ctrl-C keeps what was computed, killed runs resume -------------------------------

def _start(argv, cwd, env=None):
    return subprocess.Popen([*CLI, *argv], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **(env or {})}, start_new_session=True)


def _wait_for(cond, proc, timeout=240.0):
    t0 = time.monotonic()
    while not cond():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.05)


def _no_partial_files(folder: Path):
    left = [p for p in folder.rglob("*") if ".tmp" in p.name or p.suffix == ".start"]
    assert left == [], left


@pytest.mark.slow
def test_sigint_during_run_writes_the_computed_part_marked_interrupted(tmp_path):
    from gearbox_mbs.post.results import Results
    env = {"GEARBOX_MBS_CACHE_DIR": str(tmp_path / "cache")}
    args = ["run", "baseline", "--level", "test", "--housing", "rigid", "--t-end", "0.6"]
    p = _start([*args, "--out", "int.npz"], tmp_path, env)
    seen = []

    def progressing():       # the progress bar has moved: the time integration runs
        line = p.stderr.read(200)
        seen.append(line)
        return "/6000" in "".join(seen) and "| 0/6000" not in "".join(seen)[-40:]
    _wait_for(progressing, p)
    os.kill(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert out.startswith("interrupted: ") and "wrote int.npz" in out and "interrupted by the user (SIGINT)" in out
    part = Results.load(tmp_path / "int.npz")
    assert part.status == "interrupted" and 0 < part.time[-1] < 0.6
    assert main([*args, "--out", str(tmp_path / "full.npz"), "--quiet"]) == 0
    full = Results.load(tmp_path / "full.npz")
    n = len(part.time)
    # the same fixed-step integration: the interrupted record is the start of the uninterrupted one
    np.testing.assert_array_equal(part.time, full.time[:n])
    for k in ("mesh_force.pinion-gear.L", "speed.output"):
        np.testing.assert_allclose(part[k], full[k][:n], rtol=0, atol=1e-9 * np.abs(full[k]).max())
    _no_partial_files(tmp_path)


@pytest.mark.slow
def test_sigkill_during_run_leaves_no_file(tmp_path):
    env = {"GEARBOX_MBS_CACHE_DIR": str(tmp_path / "cache")}
    p = _start(["run", "baseline", "--level", "test", "--housing", "rigid", "--t-end", "0.6", "--out", "k.npz"],
               tmp_path, env)
    seen = []

    def progressing():
        seen.append(p.stderr.read(200))
        return "/6000" in "".join(seen)
    _wait_for(progressing, p)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate(timeout=60)
    assert [x.name for x in tmp_path.iterdir() if x.name != "cache"] == []     # nothing half-written


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_sweep_resumes_to_the_uninterrupted_table(tmp_path, sig):
    (tmp_path / "s.toml").write_text(
        'name = "k"\nrunner = "gearbox_mbs.workflows.sweep_runners:oscillator_case"\n[base]\nf_n_hz = 2.0\nzeta = 0.01\n'
        'steps_per_period = 2048\n[grid]\nf_drive_hz = [1.0, 1.5, 2.5, 3.0, 3.5, 4.0]\n')
    args = ["sweep", "s.toml", "--workers", "1", "--no-plots", "--quiet"]
    p = _start([*args, "--out", "cut"], tmp_path)
    _wait_for(lambda: len(list((tmp_path / "cut" / "cases").glob("*.json"))) >= 1, p)
    (os.killpg if sig == signal.SIGKILL else os.kill)(p.pid, sig)
    p.communicate(timeout=60)
    assert p.returncode != 0
    done = len(list((tmp_path / "cut" / "cases").glob("*.json")))
    assert 1 <= done < 6
    r = subprocess.run([*CLI, *args, "--out", "cut", "--json"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["n_skipped"] == done
    r = subprocess.run([*CLI, *args, "--out", "whole"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "cut" / "summary.csv").read_text() == (tmp_path / "whole" / "summary.csv").read_text()
    _no_partial_files(tmp_path / "cut")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_basin_resumes_to_the_uninterrupted_map(tmp_path, sig):
    from gearbox_mbs.io import load_npz
    args = ["basin", "--grid", "60", "--periods", "64", "--steps", "16", "--quiet"]   # 3600 cells: 2 chunks
    p = _start([*args, "--checkpoint", "ck.npz", "--out", "cut.npz"], tmp_path)
    _wait_for(lambda: (tmp_path / "ck.npz").is_file(), p, timeout=600)
    (os.killpg if sig == signal.SIGKILL else os.kill)(p.pid, sig)
    p.communicate(timeout=60)
    assert not (tmp_path / "cut.npz").exists()
    r = subprocess.run([*CLI, *args, "--checkpoint", "ck.npz", "--out", "cut.npz", "--json"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["resumed_cells"] == 2000
    r = subprocess.run([*CLI, *args, "--out", "whole.npz"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a, b = load_npz(tmp_path / "cut.npz")[0], load_npz(tmp_path / "whole.npz")[0]
    assert np.array_equal(a["codes"], b["codes"]) and np.array_equal(a["periods"], b["periods"])
    _no_partial_files(tmp_path)


@pytest.mark.slow
def test_killed_study_resumes_to_the_uninterrupted_tables(tmp_path):
    env = {"GEARBOX_MBS_CACHE_DIR": str(tmp_path / "cache")}
    args = ["study", "--level", "test", "--housing", "rigid", "--cases", "perfect,tilt", "--workers", "1",
            "--no-figures", "--quiet", "--t-end", "0.2"]
    p = _start([*args, "--out", "cut"], tmp_path, env)
    _wait_for(lambda: (tmp_path / "cut" / "perfect.npz").is_file(), p, timeout=600)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate(timeout=60)
    assert not (tmp_path / "cut" / "study_metrics.csv").exists()
    r = subprocess.run([*CLI, *args, "--out", "cut", "--json"], cwd=tmp_path, capture_output=True, text=True,
                       env={**os.environ, **env})
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["cases"]["perfect"]["skipped"] is True
    r = subprocess.run([*CLI, *args, "--out", "whole"], cwd=tmp_path, capture_output=True, text=True,
                       env={**os.environ, **env})
    assert r.returncode == 0, r.stderr
    for name in ("study_metrics.csv", "study_table.csv"):
        assert (tmp_path / "cut" / name).read_text() == (tmp_path / "whole" / name).read_text()
    _no_partial_files(tmp_path / "cut")
