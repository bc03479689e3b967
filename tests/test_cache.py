"""The per-user cache folder and the bundled catalog: where entries go, what happens to a damaged entry,
how scenarios are found by name. Behavioural checks (no physics): each asserts an outcome the code could get
wrong (a wrong folder, a traceback instead of a rebuild, a silently wrong module)."""

import importlib
from pathlib import Path

import numpy as np
import pytest

from gearbox_mbs import cache
from gearbox_mbs.catalog import load_scenario, scenario_names
from gearbox_mbs.cli import main
from gearbox_mbs.io import save_npz_atomic


def test_cache_folder_follows_the_environment_variable_at_call_time(monkeypatch, tmp_path):
    monkeypatch.setenv(cache.ENV_VAR, str(tmp_path / "c"))
    assert cache.folder(cache.USER_CACHE, "housing") == tmp_path / "c" / "housing"
    assert cache.folder(tmp_path / "mine", "housing") == tmp_path / "mine"    # an explicit folder as given
    assert cache.folder(None, "housing") is None                               # no cache
    monkeypatch.delenv(cache.ENV_VAR)
    default = cache.root()
    assert default.is_absolute() and "gearbox_mbs" in default.parts[-2:]
    assert Path(importlib.import_module("gearbox_mbs").__file__).parent not in default.parents


def test_cache_dir_option_sets_the_folder_for_the_process_and_refuses_a_file(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv(cache.ENV_VAR, "")                 # restored after the test (set_root writes it)
    monkeypatch.setattr(cache, "_NUMBA_SET_HERE", False)    # leave numba's folder alone here
    assert cache.set_root(tmp_path / "x") == tmp_path / "x"
    assert cache.root() == tmp_path / "x"
    (tmp_path / "f").write_text("")
    assert main(["housing", "--cache-dir", str(tmp_path / "f"), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--cache-dir" in err and "is a file" in err


def test_a_damaged_entry_is_reported_in_one_line_and_rebuilt(tmp_path, capsys):
    path = tmp_path / "e.npz"
    save_npz_atomic(path, {"a": np.arange(1000.0)}, {"key": "k1"})

    def load(p):
        with np.load(p) as f:
            return f["a"].copy()
    assert load(path)[-1] == 999.0
    assert cache.load_verified(path, load, lambda a: a.size == 1000) is not None
    assert capsys.readouterr().err == ""
    path.write_bytes(path.read_bytes()[:500])                       # truncated
    assert cache.load_verified(path, load) is None
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rebuilding" in err and str(path) in err
    save_npz_atomic(path, {"a": np.arange(3.0)}, {})               # readable, but not what the key says
    assert cache.load_verified(path, load, lambda a: a.size == 1000) is None
    assert "does not match" in capsys.readouterr().err


def test_bundled_scenarios_load_by_name_and_the_study_cases_are_among_them():
    from gearbox_mbs.workflows.study import CASES
    names = scenario_names()
    assert set(CASES.values()) <= set(names)
    mod = load_scenario("baseline")
    assert mod is importlib.import_module("gearbox_mbs.catalog.scenarios.baseline")
    assert callable(mod.gearbox) and callable(mod.scenario)


def test_run_with_an_unknown_name_lists_the_bundled_scenarios(capsys):
    assert main(["run", "no_such_case"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "baseline" in err and "tilt_0p03deg" in err


def test_a_scenario_file_of_ones_own_runs_by_path(tmp_path):
    script = tmp_path / "my_case.py"
    script.write_text("from gearbox_mbs.catalog.scenarios import baseline\n"
                      "def gearbox(level):\n    return baseline.gearbox(level)\n"
                      "def scenario(level):\n    return baseline.scenario(level)\n")
    mod = load_scenario(str(script))
    assert mod.gearbox is not None and mod.scenario("test").name == load_scenario("baseline").scenario("test").name
    with pytest.raises(FileNotFoundError):
        load_scenario(str(tmp_path / "missing.py"))
