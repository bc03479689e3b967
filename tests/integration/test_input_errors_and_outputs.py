"""Input checks and file outputs outside the reduced models: Scenario.deviations validation, ``spectrum`` option checks,
the power-split progress bar, atomic ``.vtu`` output, ``Peak.as_dict``."""

import json
import math

import meshio
import numpy as np
import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.inputs.scenario import Scenario

DEV = HalfDeviation(gear="pinion", half="L", crowning=10e-6)


# --- Scenario.deviations -------------------------------------------------------------------------------

@pytest.mark.parametrize("value", [1.5, 3, {"gear": "pinion"}, "pinion", (DEV, 1.0), None])
def test_deviation_values_that_are_no_half_deviation_tuples_name_the_mesh(value):
    with pytest.raises(ParameterError) as err:
        Scenario(deviations={"pinion-gear": value})
    assert err.value.field == "deviations['pinion-gear']"
    msg = str(err.value)
    assert repr(value) in msg and "HalfDeviation" in msg and "\n" not in msg


@pytest.mark.parametrize("value", [2.0, [("pinion-gear", (DEV,))], "pinion-gear"])
def test_deviations_must_be_a_mapping(value):
    with pytest.raises(ParameterError, match=r"^deviations = .* must be a mapping mesh name"):
        Scenario(deviations=value)


def test_deviation_keys_must_be_mesh_names():
    with pytest.raises(ParameterError, match=r"^deviations\[1\] = "):
        Scenario(deviations={1: 2.0})


def test_deviation_iterables_are_stored_as_tuples_without_losing_entries():
    # a generator must not be consumed by the type check (the stored tuple would be empty)
    sc = Scenario(deviations={"a": DEV, "b": [DEV, DEV], "c": (d for d in (DEV, DEV, DEV))})
    assert sc.deviations == {"a": (DEV,), "b": (DEV, DEV), "c": (DEV, DEV, DEV)}


# --- spectrum options ----------------------------------------------------------------------------------

FS = 1000.0


@pytest.fixture(scope="module")
def chirp_step_csv(tmp_path_factory):
    """2 s at 1 kHz with a time column: 50 Hz (1.0 amplitude) for t < 1 s, then 120 Hz (0.5)."""
    t = np.arange(2000) / FS
    x = np.where(t < 1.0, np.sin(2 * np.pi * 50.0 * t), 0.5 * np.sin(2 * np.pi * 120.0 * t))
    p = tmp_path_factory.mktemp("spec") / "step.csv"
    np.savetxt(p, np.c_[t, x], delimiter=",", header="time [s],acc [m/s2]", comments="")
    return p


def _cli_error(capsys, argv):
    assert main(argv) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, cap.err
    return lines[0]


@pytest.mark.parametrize("value", ["-1", "nan", "2.5"])
def test_spectrum_t_start_outside_the_record_is_one_line_error(capsys, chirp_step_csv, value):
    line = _cli_error(capsys, ["spectrum", str(chirp_step_csv), "--t-start", value, "--json"])
    # the record spans [0, 1.999] s (2000 samples at 1 kHz)
    assert f"--t-start = {float(value)!r} is invalid" in line and "[0, 1.999] s" in line


def test_spectrum_t_start_cuts_the_window(capsys, chirp_step_csv):
    assert main(["spectrum", str(chirp_step_csv), "--t-start", "1.0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_samples"] == 1000 and out["t_start_s"] == 1.0
    big = max(out["peaks"], key=lambda p: p["amplitude"])
    # only the 120 Hz part is left: 1 Hz bins, Hann amplitude within 2 % after the scalloping correction
    assert big["frequency_hz"] == pytest.approx(120.0, abs=0.1)
    assert big["amplitude"] == pytest.approx(0.5, rel=0.02)


def test_spectrum_t_start_may_be_negative_for_a_pretrigger_record(capsys, tmp_path):
    # a record whose first sample is at −0.5 s: −0.2 s is inside it and keeps 0.2 s + 1.5 s of samples
    t = -0.5 + np.arange(2000) / FS
    p = tmp_path / "pre.csv"
    np.savetxt(p, np.c_[t, np.sin(2 * np.pi * 50.0 * t)], delimiter=",", header="time [s],acc", comments="")
    assert main(["spectrum", str(p), "--t-start", "-0.2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n_samples"] == 1700
    line = _cli_error(capsys, ["spectrum", str(p), "--t-start", "-0.6", "--json"])
    assert "--t-start = -0.6 is invalid: must be in [-0.5, 1.499] s" in line


@pytest.mark.parametrize("option, value, valid", [
    ("--fs", "-5", "(0, inf) Hz"), ("--fs", "nan", "(0, inf) Hz"), ("--n-peaks", "0", "[1, inf]"),
    ("--threshold-db", "-3", "[0, inf) dB"), ("--fmax", "0", "(0, inf) Hz"), ("--label-tol", "-1", "(0, inf) Hz"),
    ("--speed-tolerance", "-1", "[0, 50] %")])
def test_spectrum_numeric_options_are_checked_by_their_names(capsys, tmp_path, option, value, valid):
    p = tmp_path / "notime.csv"      # no time column: --fs is needed, so every option reaches its check
    np.savetxt(p, np.sin(np.arange(500) * 0.3)[:, None], delimiter=",", header="acc", comments="")
    argv = ["spectrum", str(p), option, value] + ([] if option == "--fs" else ["--fs", "1000"])
    line = _cli_error(capsys, argv)
    assert line.startswith(f"gearbox-mbs spectrum: error: {option} = ") and valid in line


# --- power split progress bar --------------------------------------------------------------------------

def test_power_split_progress_bar_reaches_its_total(monkeypatch):
    import tqdm.auto as tqdm_mod

    from gearbox_mbs.reduced.power_split import simulate
    from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed

    seen = []

    class Recorder(tqdm_mod.tqdm):
        def close(self):
            seen.append((self.n, self.total))
            super().close()

    monkeypatch.setattr(tqdm_mod, "tqdm", Recorder)
    model = seed.lumped_model()
    fm = model.mesh_frequency_hz()
    res = simulate(model, 10.5 / fm, 24, quiet=False)    # 252 steps: not a multiple of the 200-step update
    nsteps = len(res.time) - 1
    assert nsteps == math.ceil(10.5 * 24 - 1e-9) == 252
    assert seen and set(seen) == {(nsteps, nsteps)}     # (tqdm may close twice: close() and __del__)


# --- atomic .vtu output --------------------------------------------------------------------------------

def _one_tet_housing():
    """A one-tetrahedron 'housing' with two modal coordinates of known stiffness and mass."""
    from gearbox_mbs.fem.craig_bampton import ReducedHousing
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    basis = np.zeros((12, 2))
    basis[9, 0] = 2e-3                     # mode 1: node 3 along x
    basis[1::3, 1] = [1e-3, 2e-3, 3e-3, 4e-3]   # mode 2: every node along y
    K, M = np.diag([4.0e6, 9.0e6]), np.diag([1.0, 0.25])     # ω² = 4e6, 36e6 rad²/s²
    return ReducedHousing(points=pts, tets=np.array([[0, 1, 2, 3]]), surface=np.zeros((0, 3), int),
                          interface_names=("base",), interface_nodes={"base": np.array([0])},
                          interface_weights={}, interface_centres={}, mode_basis=basis,
                          fixed_interface_hz=np.zeros(0), mass_reduced=M, stiffness_reduced=K,
                          f_reduced_hz=np.zeros(0), total_mass=1.0, inertia_local=np.eye(3), chi_u=np.zeros(3),
                          ffrf={}, n_static=0, n_modes=2, mesh_hash="", settings={})


def test_modes_vtu_holds_unit_max_shapes(tmp_path):
    from gearbox_mbs.fem import vtu
    path = vtu.write_modes_vtu(_one_tet_housing(), tmp_path / "sub" / "modes.vtu", n=2)
    m = meshio.read(str(path))
    # ascending ω² = 4e6, 36e6: mode 1 is node 3 along x, mode 2 every node along y ∝ 1, 2, 3, 4
    np.testing.assert_allclose(np.abs(m.point_data["mode_01"][3]), [1.0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(np.abs(m.point_data["mode_02"][:, 1]), [0.25, 0.5, 0.75, 1.0], atol=1e-12)
    assert sorted(p.name for p in path.parent.iterdir()) == ["modes.vtu"]      # no temporary left


def _failing_vtu_writer(filename, mesh, **kw):
    with open(filename, "w") as fh:
        fh.write("<?xml version")                 # a partial file, then the disk is full
    raise OSError(28, "No space left on device")


def test_failed_vtu_write_keeps_the_previous_file(tmp_path, monkeypatch):
    from gearbox_mbs.fem import vtu
    h = _one_tet_housing()
    path = vtu.write_modes_vtu(h, tmp_path / "modes.vtu", n=2)
    old = path.read_bytes()
    ts = tmp_path / "ts"
    vtu.write_time_series_vtu(h, ts, [0.0, 0.1], np.zeros((2, 2)))
    frame = ts / "housing_00001.vtu"
    old_frame = frame.read_bytes()
    monkeypatch.setitem(meshio._helpers._writer_map, "vtu", _failing_vtu_writer)
    with pytest.raises(OSError, match="No space left"):
        vtu.write_modes_vtu(h, path, n=2)
    assert path.read_bytes() == old
    with pytest.raises(OSError, match="No space left"):
        vtu.write_time_series_vtu(h, ts, [0.0, 0.1], np.ones((2, 2)))
    assert frame.read_bytes() == old_frame
    assert sorted(p.name for p in tmp_path.iterdir()) == ["modes.vtu", "ts"]
    assert sorted(p.name for p in ts.iterdir()) == ["housing.pvd", "housing_00000.vtu", "housing_00001.vtu"]


def test_modes_vtu_keeps_the_analytic_frequencies_as_field_data(tmp_path):
    # meshio 5.3's vtu writer drops field_data: the frequencies must still reach the file
    from gearbox_mbs.fem import vtu
    m = meshio.read(str(vtu.write_modes_vtu(_one_tet_housing(), tmp_path / "modes.vtu", n=2)))
    # f = √(k/m) / 2π: 2000/2π and 6000/2π Hz (written with 17 digits: round trip to 1e-15)
    np.testing.assert_allclose(m.field_data["mode_frequencies_hz"], [2000 / (2 * np.pi), 6000 / (2 * np.pi)],
                               rtol=1e-15)
    assert "mode_02" in m.point_data and m.cells[0].data.tolist() == [[0, 1, 2, 3]]


# --- Peak.as_dict --------------------------------------------------------------------------------------

def test_peak_as_dict_is_json_and_carries_the_line():
    from gearbox_mbs.post import signal as sig
    t = np.arange(4000) / FS
    x = 0.8 * np.cos(2 * np.pi * 125.0 * t + 0.3)       # on a bin (Δf = 0.25 Hz)
    peaks = sig.find_peaks(sig.amplitude_spectrum(x, FS, "hann"), n_peaks=1)
    d = json.loads(json.dumps([p.as_dict() for p in peaks]))[0]
    assert set(d) == {"frequency_hz", "amplitude", "label", "phase_rad"}
    # a line on a bin: frequency to 1e-6 Hz, amplitude to 1e-6 of 0.8, phase to 1e-6 rad
    assert d["frequency_hz"] == pytest.approx(125.0, abs=1e-6)
    assert d["amplitude"] == pytest.approx(0.8, rel=1e-6)
    assert d["phase_rad"] == pytest.approx(0.3, abs=1e-6)
    assert d["label"] is None


# --- steady window (shared by spectrum, compare, study, plotting) --------------------------------------

def test_steady_window_start_must_lie_in_the_record():
    from gearbox_mbs.post import signal as sig
    x = np.arange(1000.0)                                 # 1 s at 1 kHz: samples at t0 + n/fs
    with pytest.raises(ParameterError, match=r"^t_start_s = -1.0 is invalid: must be in \[0, 0.999\] s$"):
        sig.steady_window(x, FS, -1.0)
    with pytest.raises(ParameterError, match=r"^t_start_s = nan is invalid: must be finite"):
        sig.steady_window(x, FS, float("nan"))
    # a record starting at −0.5 s (pretrigger): −0.2 s keeps the samples from n = 300 on
    y = sig.steady_window(x, FS, -0.2, t0_s=-0.5)
    assert y[0] == 300.0 and y.size == 700
    with pytest.raises(ParameterError, match=r"must be in \[-0.5, 0.499\] s"):
        sig.steady_window(x, FS, -0.6, t0_s=-0.5)
    # a record starting later than 0: a start of 0 means its first sample (the default of every caller)
    assert sig.steady_window(x, FS, 0.0, t0_s=2.0).size == 1000


# --- study report as JSON ------------------------------------------------------------------------------

def test_study_report_json_has_null_not_nan_for_missing_numbers(tmp_path):
    # `study --json` printed the Python token NaN for every number not available (a case not run, no housing):
    # not JSON, strict parsers (JavaScript, jq) reject it; the JSON contract's "not available" is null
    from gearbox_mbs.workflows.study import StudyReport, StudySettings, comparison_rows
    s = StudySettings(level="test", housing="rigid")
    rows = comparison_rows({}, s)                       # no case run: every "ours" is NaN
    assert rows and all(math.isnan(r["ours"]) for r in rows)
    seeds = [r["seed"] for r in rows]
    rep = StudyReport(tmp_path, s, {"perfect": {"status": "missing", "skipped": False, "wall_s": math.nan}},
                      tmp_path / "t.csv", tmp_path / "t.md", tmp_path / "m.csv", [], rows, 1.5)
    d = json.loads(json.dumps(rep.to_dict(), allow_nan=False))     # strict: raises on NaN/inf
    assert all(r["ours"] is None for r in d["table"]) and d["cases"]["perfect"]["wall_s"] is None
    # finite numbers are kept as they are (the seed's published values)
    assert [r["seed"] for r in d["table"]] == [v if math.isfinite(v) else None for v in seeds]
    assert any(v is not None for v in (r["seed"] for r in d["table"])) and d["wall_s"] == 1.5


# --- no half-written outputs ---------------------------------------------------------------------------

def test_spectrum_bad_waterfall_option_writes_no_plot(capsys, chirp_step_csv, tmp_path):
    # --plot was written before --segment / --speed-channel / the --waterfall path were checked: exit 2 with a
    # plot on disk. Now every option and output path is checked before the first file is written.
    plot, wf = tmp_path / "a.png", tmp_path / "w.png"
    below_file = chirp_step_csv.parent / chirp_step_csv.name / "w.png"
    for extra in (["--waterfall", str(wf), "--segment", "-1"], ["--waterfall", str(wf), "--speed-channel", "nope"],
                  ["--waterfall", str(below_file)]):
        line = _cli_error(capsys, ["spectrum", str(chirp_step_csv), "--plot", str(plot), *extra])
        assert ("--segment" in line or "nope" in line or "--waterfall" in line), line
        assert not plot.exists() and not wf.exists()
    line = _cli_error(capsys, ["spectrum", str(chirp_step_csv), "--plot", str(tmp_path)])
    assert line == f"gearbox-mbs spectrum: error: --plot is a folder (give a file name): {tmp_path}"
    # and the good case still writes both
    assert main(["spectrum", str(chirp_step_csv), "--plot", str(plot), "--waterfall", str(wf), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert plot.is_file() and wf.is_file() and out["plot"] == str(plot) and out["waterfall"] == str(wf)


def test_run_refuses_an_unwritable_out_before_simulating(capsys, monkeypatch, tmp_path):
    import gearbox_mbs.simulation as simulation

    def must_not_run(self):
        raise AssertionError("simulated although --out cannot be written")
    monkeypatch.setattr(simulation.Simulation, "run", must_not_run)
    blocker = tmp_path / "file.npz"
    blocker.write_bytes(b"x")
    line = _cli_error(capsys, ["run", "baseline", "--level", "test",
                               "--out", str(blocker / "res.npz")])
    assert line == f"gearbox-mbs run: error: --out lies below a file, not a folder: {blocker}"


@pytest.mark.parametrize("option, value", [("--segment", "0.1"), ("--speed-channel", "speed.input")])
def test_spectrum_waterfall_options_without_waterfall_are_one_error(capsys, chirp_step_csv, option, value):
    # they were ignored silently (the spectrum printed as if they had not been given)
    line = _cli_error(capsys, ["spectrum", str(chirp_step_csv), option, value, "--json"])
    assert line.startswith(f"gearbox-mbs spectrum: error: {option} = ") and "--waterfall" in line
