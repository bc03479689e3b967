"""The seed 002/003 error-scenario study (gearbox_mbs.workflows.study, `gearbox-mbs study`): invariants of its cases,
the shape of its table, resume, and one deviation definition for scenario scripts and sweeps.

The other two invariants of the study run slow and live in tests/integration/test_compare_scenarios.py (not duplicated here):
``test_crowning_lowers_the_mesh_force_at_the_mesh_frequency_under_tilt`` and
``test_eccentricity_puts_a_line_at_the_eccentric_shaft_frequency``.
"""

import csv
import json
import math

import numpy as np
import pytest

from gearbox_mbs.catalog.gearboxes.seed002_deviations import SEED_DEVIATIONS
from gearbox_mbs.workflows import study
from gearbox_mbs.workflows.study import StudySettings

# a tiny run: test model (8/8 shaft elements, 6 slices), rigid housing, 0.03 s load ramp, 0.06 s steady window
SMALL = StudySettings(level="test", housing="rigid", t_end=0.12, steady_start=0.06)


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    pytest.importorskip("exudyn")
    out = tmp_path_factory.mktemp("study")
    rep = study.run_study("perfect", SMALL, out, workers=1, quiet=True, figures=False)
    assert rep.cases["perfect"]["status"] == "ok"
    return out, rep


def _metrics(out, name="perfect"):
    from gearbox_mbs.post.results import Results
    return study.case_metrics(Results.load(out / f"{name}.npz"))


def test_perfect_gears_share_the_load_equally_and_cancel_the_axial_forces(small_study):
    out, _ = small_study
    m = _metrics(out)
    # herringbone balance: the floating output shaft centres itself until both halves carry the same load.
    # 0.5 %: what is left of the 0.03 s ramp's axial shuttle transient in a 0.06 s window
    assert m["mean_R_n"] / m["mean_L_n"] == pytest.approx(1.0, abs=5e-3)
    # each half thrusts F_n·sin β_b axially, with opposite hands: the sum vanishes (0.5 % of one half's thrust)
    assert abs(m["axial_sum_n"]) < 5e-3 * abs(m["axial_L_n"])
    assert m["axial_L_n"] * m["axial_R_n"] < 0
    # statics: both halves together carry T2 / (r_b2 cos β_b) along their normals (seed gear z2 = 32,
    # m_n = 25 mm, β = 26°, α_n = 20°, T2 = 560 kN·m); 3 % for the friction moment (μ = 0.15) of the
    # sliding forces, which the pure-normal statics leaves out
    beta, alpha_n = math.radians(26.0), math.radians(20.0)
    alpha_t = math.atan(math.tan(alpha_n) / math.cos(beta))
    r_b2 = 0.5 * 32 * 0.025 / math.cos(beta) * math.cos(alpha_t)
    beta_b = math.asin(math.sin(beta) * math.cos(alpha_n))
    total = 560e3 / (r_b2 * math.cos(beta_b))
    assert m["mean_L_n"] + m["mean_R_n"] == pytest.approx(total, rel=0.03)
    assert abs(m["axial_L_n"]) == pytest.approx(m["mean_L_n"] * math.sin(beta_b), rel=1e-3)


# the seed's numbers, typed from the seed texts (002 §4, Table 2, §5.1.2; 003 tables) — not from the code
SEED_ROWS = [
    ("mesh force at GMF", "tilt", 7019), ("mesh force at GMF", "crowning_tilt", 5411),
    ("mesh force at GMF", "eccentricity", 6371), ("mesh force at GMF", "crowning_eccentricity", 5273),
    ("housing acceleration at GMF", "tilt", 1433), ("housing acceleration at GMF", "crowning_tilt", 1207),
    ("housing acceleration at GMF", "eccentricity", 1444),
    ("housing acceleration at GMF", "crowning_eccentricity", 1218),
    ("crowning reduction of the housing acceleration", "tilt", 15.8),
    ("crowning reduction of the housing acceleration", "eccentricity", 15.6),
    ("strongest steady mesh-force line", "tilt", 7.81),
    ("strongest steady mesh-force line", "eccentricity", 26.91),
    ("L/R phase", "tilt", 180), ("L/R phase", "eccentricity", 180),
    ("mesh frequency", "perfect", 250), ("mesh frequency", "field_226hz", 226.2),
    ("mesh frequency", "field_177hz", 177.13),
]


def test_study_table_has_the_seed_rows_and_numbers(small_study):
    out, rep = small_study
    with open(out / "study_table.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    for quantity, case, value in SEED_ROWS:
        hit = [r for r in rows if r["quantity"].startswith(quantity) and r["case"] == case]
        assert len(hit) == 1, (quantity, case)
        assert float(hit[0]["seed"]) == pytest.approx(value, abs=0.05), (quantity, case)
    # the crowning reduction of the mesh force implied by Table 2: 1 − 5411/7019 and 1 − 5273/6371
    red = {r["case"]: float(r["seed"]) for r in rows if r["quantity"].startswith("crowning reduction of the mesh")}
    assert red == pytest.approx({"tilt": 22.91, "eccentricity": 17.23}, abs=0.01)
    # our side of a case that ran: the GMF (25 teeth × 600 rpm / 60 = 250 Hz) and both halves' GMF force
    gmf = next(r for r in rows if r["quantity"] == "mesh frequency" and r["case"] == "perfect")
    assert float(gmf["ours"]) == pytest.approx(250.0, rel=1e-12)
    force = next(r for r in rows if r["quantity"].startswith("mesh force at GMF") and r["case"] == "perfect")
    assert float(force["ours"]) == max(float(force["ours_L"]), float(force["ours_R"])) > 0
    # a seed number we differ from always carries a reason
    for r in rows:
        if r["seed"] and r["ours"] and r["case"] != "perfect":
            assert r["reason"]
    md = (out / "study_table.md").read_text()
    assert "| quantity | case | seed | ours |" in md and "7019" in md and "level `test`, housing `rigid`" in md


def test_resume_skips_finished_cases_and_refuses_mixed_setups(small_study, monkeypatch):
    out, _ = small_study
    npz = out / "perfect.npz"
    before = npz.stat().st_mtime_ns

    def boom(*a, **k):
        raise AssertionError("a finished case was run again")
    monkeypatch.setattr(study, "run_case", boom)
    rep = study.run_study("perfect", SMALL, out, workers=1, quiet=True, figures=False)
    assert rep.cases["perfect"]["skipped"] and npz.stat().st_mtime_ns == before
    with pytest.raises(ValueError, match="another --out"):
        study.run_study("perfect", StudySettings(level="test", housing="rigid", t_end=0.1), out, quiet=True)


def test_cli_study_json_on_finished_cases(small_study, capsys):
    from gearbox_mbs.cli import main
    out, _ = small_study
    code = main(["study", "--cases", "perfect", "--level", "test", "--housing", "rigid", "--t-end", "0.12",
                 "--out", str(out), "--workers", "1", "--no-figures", "--json"])
    assert code == 0
    # --t-end 0.12 at level test gives a steady window from min(0.1, t_end/2) = 0.06 s: the SMALL set-up
    rep = json.loads(capsys.readouterr().out)
    assert rep["cases"]["perfect"]["skipped"] and rep["settings"] == SMALL.describe()
    assert main(["study", "--cases", "nonsense", "--out", str(out)]) == 2


def test_case_names_and_settings_are_validated():
    assert study.expand_cases("all") == list(study.CASES)
    assert study.expand_cases("tilt_sweep")[0] == "perfect" and study.expand_cases("tilt_sweep")[-1] == "tilt"
    with pytest.raises(ValueError, match="cases"):
        study.expand_cases("perfect,bogus")
    with pytest.raises(ValueError, match="housing"):
        StudySettings(housing="soft")
    assert StudySettings(level="test").t_end == 0.42 and StudySettings(level="test").steady_start == 0.1


def test_cli_study_bad_cases_or_out_is_one_line_exit_2(tmp_path, capsys):
    """An empty --cases (was: silently the whole seven-case study), an --out that is a file (was: a
    FileExistsError traceback) and a --t-end without a steady window are rejected before anything runs."""
    from gearbox_mbs.cli import main
    f = tmp_path / "a_file"
    f.write_text("x")
    for argv, field in ((["--cases", ",", "--out", str(tmp_path / "o")], "cases"),
                        (["--cases", "perfect", "--out", str(f)], "--out")):
        assert main(["study", *argv]) == 2
        err = capsys.readouterr().err
        assert field in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
    # a run too short for a steady window (was: simulated, then failed in the table step)
    assert main(["study", "--cases", "perfect", "--level", "test", "--t-end", "0.001",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--t-end" in capsys.readouterr().err and not (tmp_path / "o").exists()
    assert main(["study", "--cases", "perfect", "--housing-damping", "1.5", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--housing-damping" in err and len(err.strip().splitlines()) == 1 and not (tmp_path / "o").exists()
    with pytest.raises(ValueError, match="steady window"):
        StudySettings(level="test", t_end=0.2, steady_start=0.19)


@pytest.mark.parametrize("script, params", [
    ("tilt_0p03deg", {"tilt_deg": 0.03}),
    ("eccentricity_0p2mm", {"eccentricity_m": 0.2e-3}),
    ("crowning_tilt", {"tilt_deg": 0.03, "crowning_m": 0.02e-3}),
    ("crowning_eccentricity", {"eccentricity_m": 0.2e-3, "crowning_m": 0.02e-3}),
])
def test_sweep_adapter_builds_the_scenario_scripts_deviations(script, params):
    # a sweep over baseline.py with tilt_deg / eccentricity_m / crowning_m must simulate the same deviations as
    # the scenario scripts (left half of the output gear, tilt turning with it — the 7.81 Hz line), as the
    # adapter's _run_standard builds them and as the shipped sweep files spell them out
    import importlib

    from gearbox_mbs.workflows.sweep import load_sweep
    from gearbox_mbs.workflows.sweep_runners import standard_deviations
    mod = importlib.import_module(f"gearbox_mbs.catalog.scenarios.{script}")
    want = set(mod.scenario("test").deviations["pinion-gear"])
    assert set(standard_deviations(dict(params), defaults=SEED_DEVIATIONS)) == want
    base = load_sweep("tolerance_mc").base
    keys = {k: v for k, v in base.items() if k not in ("level", "housing")}
    assert set(standard_deviations({**keys, **params})) == want


@pytest.mark.slow
def test_tilt_rocks_the_two_halves_in_opposition_at_the_output_shaft_frequency(tmp_path):
    # seed 002 §4.1 / 003: the low-frequency fluctuation of the two halves is 180° out of phase (the floating
    # output shaft shuttles axially and unloads one half as it loads the other). Test model, rigid housing,
    # 0.1 … 0.42 s (2.5 periods of 7.81 Hz); 15° for the leakage of the strong GMF/low lines in so short a window
    pytest.importorskip("exudyn")
    s = StudySettings(level="test", housing="rigid")
    study.run_study("tilt", s, tmp_path, quiet=True, figures=False)
    m = _metrics(tmp_path, "tilt")
    assert abs(abs(m["lr_phase_fout_deg"]) - 180.0) < 15.0
    assert min(m["fout_L_n"], m["fout_R_n"]) > 100.0   # a real line, not leakage (perfect gears: ~1 N)


def test_housing_headline_is_the_radial_line_of_action_component_at_the_louder_output_seat():
    """Synthetic record (no simulation): mean transverse mesh force along u = (sin 22°, cos 22°) and seat
    accelerations with known GMF amplitudes per axis. The headline equals the analytic projection
    |A_x u_x + A_y u_y| of the louder output seat (in-phase x and y: amplitudes add), the 'perp' direction
    |−A_x u_y + A_y u_x|, the loudest seat × axis is the input seat's z; every seat × axis is in the table."""
    from gearbox_mbs.post.results import Results

    fs, gmf = 5000.0, 250.0
    t = np.arange(0.0, 1.2, 1.0 / fs)
    g = np.sin(2 * np.pi * gmf * t)
    ang = math.radians(22.0)
    u = np.array([math.sin(ang), math.cos(ang)])
    ch = {f"mesh_force_{a}.{study.MESH}.{h}": np.full(t.size, 7e5 * c) + 1e3 * g for h in "LR"
          for a, c in (("x", u[0]), ("y", u[1]), ("z", 0.0))}
    amps = {"seat-input-fixed": (0.2, 0.3, 9.0), "seat-output-a": (1.0, 2.0, 0.1), "seat-output-b": (0.5, 0.4, 0.2)}
    for seat, (ax, ay, az) in amps.items():
        ch.update({f"housing_acc.{seat}.x": ax * g, f"housing_acc.{seat}.y": ay * g, f"housing_acc.{seat}.z": az * g})
    res = Results(time=t, channels=ch, metadata={"steady_start": 0.2})
    m = study.housing_metrics(res, gmf, 7.8125, lambda k: res[k][res.window()])
    assert m["loa_angle_deg"] == pytest.approx(22.0, abs=1e-6)
    want = amps["seat-output-a"][0] * u[0] + amps["seat-output-a"][1] * u[1]
    assert m["hacc_gmf_channel"] == "seat-output-a.loa"
    assert m["hacc_gmf_ms2"] == pytest.approx(want, rel=1e-3)
    assert m["hacc.seat-output-a.perp.gmf"] == pytest.approx(abs(-1.0 * u[1] + 2.0 * u[0]), rel=1e-3)
    assert m["hacc_max_channel"] == "seat-input-fixed.z" and m["hacc_max_gmf_ms2"] == pytest.approx(9.0, rel=1e-3)
    rows = study.housing_table_rows({"tilt": m})
    assert {r["seat"] for r in rows} == set(amps)
    assert all(f"{a}_gmf_mm_s2" in r for r in rows for a in study.HOUSING_AXES)


def test_housing_damping_is_a_validated_study_setting():
    from gearbox_mbs.errors import ParameterError
    from gearbox_mbs.mbs.housing import HOUSING_DAMPING_RATIO
    assert StudySettings().housing_damping_ratio == HOUSING_DAMPING_RATIO == 0.02
    assert StudySettings(housing_damping_ratio=0.01).describe()["housing_damping_ratio"] == 0.01
    with pytest.raises(ParameterError, match="housing_damping_ratio"):
        StudySettings(housing_damping_ratio=1.0)


@pytest.mark.slow      # loads (or reduces, on a fresh machine) the coarse housing
def test_housing_erp_of_a_case_is_quadratic_in_the_load():
    # perfect gears: the mesh excitation of the linearised model (the loaded static path and the stiffness
    # fluctuation about it) grows with the torque while every slice stays in contact, so the radiated power at
    # each GMF harmonic goes with about the torque squared (no reference number). Not exactly: in this model the
    # GMF mesh force itself grows 2.007× per doubling (measured; the part not proportional to the load is not
    # identified), the ERP 4.005× (1×GMF) and 4.013× (2×GMF) — hence 2 %; a linear or cubic law would fail
    from gearbox_mbs.fem.housing import load_housing
    from gearbox_mbs.simulation import resolve_housing_element

    gb, sc = study.case_setup("perfect", "test")
    housing = load_housing("coarse", element=resolve_housing_element("coarse", None))
    one = study.housing_erp(gb, sc, housing)
    two = study.housing_erp(gb, sc.with_(torque=2.0 * sc.torque), housing)
    assert set(one) == set(study.ERP_LINES) and all(v > 0 for v in one.values())
    for line in study.ERP_LINES:
        assert two[line] == pytest.approx(4.0 * one[line], rel=0.02)
