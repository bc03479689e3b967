"""CLI errors name the option the user typed, its value in the option's unit and the valid range, in one
stderr line with exit 2, before anything is written; ``bifurcation --quiet`` and its progress bar."""

import pytest

from gearbox_mbs.cli import main

TINY_BIF = ["-n", "2", "--periods", "64", "--keep", "32", "--steps", "16", "--backend", "numpy"]


def _one_line_error(capsys, argv, tmp_path, *expected):
    out = tmp_path / "never.npz"
    assert main([*argv, "--out", str(out), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    for text in expected:
        assert text in err, err
    assert not out.exists()
    return err


# ---------------------------------------------------------------------------------------------- basin
@pytest.mark.parametrize("argv, expected", [
    (["--periods", "0"], "--periods = 0 is invalid: must be an integer in [32, inf]"),
    (["--periods", "20"], "--periods = 20 is invalid"),           # below the 32 kept Poincaré points
    (["--power-kw", "-3"], "--power-kw = -3.0 is invalid: must be in [0, 100000] kW"),   # kW, not W
    (["--speed-rpm", "0"], "--speed-rpm = 0.0 is invalid: must be in (0, 100000] r/min"),
    (["--grid", "0"], "--grid = 0 is invalid: must be an integer in [1, 4000]"),
    (["--steps", "2"], "--steps = 2 is invalid: must be an integer in [4, 100000]"),
    (["--tol", "0"], "--tol = 0.0 is invalid: must be in (0, inf)"),
    (["--zeta", "3"], "--zeta = 3.0 is invalid: must be in [0, 2]"),
    (["--seed", "-1"], "--seed = -1 is invalid"),
    (["--random", "power", "--power-kw", "5"], "--power-kw = 5.0 is invalid: must be above 10 kW"),
    (["--random", "speed", "--speed-rpm", "5"], "--speed-rpm = 5.0 is invalid: must be above 9 r/min"),
])
def test_basin_errors_name_the_option(argv, expected, capsys, tmp_path):
    _one_line_error(capsys, ["basin", *argv], tmp_path, "gearbox-mbs basin: error: " + expected)


# ---------------------------------------------------------------------------------------------- bifurcation
@pytest.mark.parametrize("argv, expected", [
    (["--periods", "0"], "--periods = 0 is invalid: must be an integer in [64, inf]"),
    (["--power-kw", "-3"], "--power-kw = -3.0 is invalid: must be in [0, 100000] kW"),
    (["--speed-rpm", "-1"], "--speed-rpm = -1.0 is invalid: must be in (0, 100000] r/min"),
    (["--steps", "2"], "--steps = 2 is invalid: must be an integer in [4, 100000]"),
    (["--num", "0"], "--num = 0 is invalid: must be an integer in [1, 100000]"),
    (["--keep", "5"], "--keep = 5 is invalid: must be an integer in [32, 200]"),
    (["--start", "-5"], "--start = -5.0 is invalid: must be in (0, 100000] r/min for --parameter speed"),
    (["--parameter", "power", "--stop", "1e6"],                    # kW as typed (was "power = 1e9 … W")
     "--stop = 1000000.0 is invalid: must be in [0, 100000] kW for --parameter power"),
    (["--parameter", "damping", "--start", "3"], "--start = 3.0 is invalid: must be in [0, 2] for --parameter damping"),
    (["--parameter", "eps", "--stop", "1"], "--stop = 1.0 is invalid: must be in [0, 1) for --parameter eps"),
    (["--parameter", "backlash", "--start", "-1"], "--start = -1.0 is invalid: must be in [0, "),
])
def test_bifurcation_errors_name_the_option(argv, expected, capsys, tmp_path):
    _one_line_error(capsys, ["bifurcation", *argv], tmp_path, "gearbox-mbs bifurcation: error: " + expected)


def test_bifurcation_check_keep_names_the_periods_option():
    from gearbox_mbs.cli.bifurcation import _check_keep
    from gearbox_mbs.errors import ParameterError
    with pytest.raises(ParameterError) as e:
        _check_keep(64, 10, 400)
    assert e.value.field == "--periods"


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_bifurcation_quiet_and_progress_bar(capsys):
    assert main(["bifurcation", *TINY_BIF]) == 0
    err = capsys.readouterr().err
    assert "bifurcation speed" in err and "2/2" in err      # the bar counts the swept values
    assert main(["bifurcation", *TINY_BIF, "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["bifurcation", *TINY_BIF, "--json"]) == 0  # --json implies no bar
    assert capsys.readouterr().err == ""


def test_bifurcation_progress_chunks_do_not_change_the_result():
    import numpy as np

    from gearbox_mbs.reduced.cell_mapping import BIFURCATION_CHUNK, bifurcation
    from gearbox_mbs.catalog.gearboxes.seed004_star import parameters
    # every value is integrated on its own: splitting the sweep into chunks for the bar is bit-identical
    v = np.linspace(6000.0, 12000.0, BIFURCATION_CHUNK + 3)
    kw = dict(n_periods=34, n_keep=32, n_steps=8, backend="numpy")
    a = bifurcation(parameters(), "speed", v, **kw)
    b = bifurcation(parameters(), "speed", v, quiet=False, **kw)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.codes, b.codes)
    assert np.array_equal(a.lyap, b.lyap, equal_nan=True)


# ---------------------------------------------------------------------------------------------- spectrum, study
@pytest.mark.parametrize("window, why", [("foo", "Invalid window name"), ("kaiser", "must have parameters")])
def test_spectrum_window_names_the_option(window, why, capsys, tmp_path):
    import numpy as np
    p = tmp_path / "sig.csv"
    np.savetxt(p, np.sin(np.arange(500) * 0.3)[:, None], delimiter=",", header="acc", comments="")
    png = tmp_path / "spec.png"
    assert main(["spectrum", str(p), "--fs", "1000", "--window", window, "--plot", str(png), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and why in err
    assert err.startswith(f"gearbox-mbs spectrum: error: --window = {window!r} is invalid: must be a scipy.signal "
                          "window name")
    assert not png.exists()


def test_study_out_errors_name_the_option(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    for out, valid in ((f, "is a file: give a folder"), (f / "sub", f"lies below the file {str(f)!r}")):
        assert main(["study", "--level", "test", "--housing", "rigid", "--cases", "perfect", "--out", str(out),
                     "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err == f"gearbox-mbs study: error: --out = {str(out)!r} is invalid: {valid}" + (
            " (the study writes one results file per case and its tables into it)\n" if out == f else ": give a folder\n")
    assert f.read_text() == "x"


@pytest.mark.parametrize("argv, expected", [
    (["--workers", "0"], "--workers = 0 is invalid: must be an integer in [1, 64]"),
    (["--cases", "bogus"], "--cases = 'bogus' is invalid: must be one of"),
    (["--cases", ","], "--cases = ',' is invalid: must name at least one case"),
])
def test_study_options_are_named(argv, expected, capsys, tmp_path):
    out = tmp_path / "o"
    assert main(["study", "--level", "test", "--housing", "rigid", "--out", str(out), "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gearbox-mbs study: error: " + expected), err
    assert not out.exists()


@pytest.mark.parametrize("kind", ["run", "garbage"])
def test_study_refuses_to_overwrite_a_file_it_did_not_write(kind, capsys, tmp_path):
    import numpy as np

    from gearbox_mbs.io import save_npz_atomic
    out = tmp_path / "o"
    out.mkdir()
    f = out / "perfect.npz"
    if kind == "run":   # the results contract of `gearbox-mbs run`: a finished run, but no study metadata
        save_npz_atomic(f, {"t": np.linspace(0.0, 0.1, 11)}, {"status": "ok", "script": "baseline"})
    else:
        f.write_bytes(b"not a zip archive")
    before = f.read_bytes()
    assert main(["study", "--level", "test", "--housing", "rigid", "--cases", "perfect", "--out", str(out),
                 "--no-figures", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"gearbox-mbs study: error: {f} ")
    assert ("no study metadata" if kind == "run" else "not a readable results file") in err
    assert f.read_bytes() == before and sorted(p.name for p in out.iterdir()) == ["perfect.npz"]
