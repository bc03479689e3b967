"""CLI ``ste``: the JSON contract, agreement with ``stiffness`` (ISO values) and the ISO K_Hβ closed form
computed here from the ``stiffness`` JSON (independent path), the plot, and one-line errors (exit 2)."""

import json
import math

import pytest

from gearbox_mbs.cli import main

SEED002 = ["--z1", "25", "--z2", "32", "--mn", "0.025", "--beta-deg", "26", "--face-width", "0.24"]
QUICK = ["--slices", "10", "--positions", "16"]
T1 = "437500"


def run_json(capsys, args):
    rc = main(args + ["--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def test_json_contract_and_iso_closed_form(capsys):
    f_by = 120.0
    r = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--helix-mismatch-um", str(f_by),
                          "--tip-relief-um", "60", "--lead-crowning-um", "10"])
    assert {"k_h_beta", "ste_mean_um", "ste_pp_um", "ste_harmonics_um", "k_h_alpha", "unloaded", "halves"} <= r.keys()
    assert len(r["ste_harmonics_um"]) == 6 and set(r["halves"]) == {"L", "R"} and r["herringbone"]
    assert len(r["ste_loaded_um"]) == len(r["roll_angle_deg"]) == 16
    assert r["ste_pp_um"] == pytest.approx(max(r["ste_loaded_um"]) - min(r["ste_loaded_um"]), rel=1e-12)
    # the ISO value from the stiffness command's c_γβ and F_t/b per helix (K_A = K_v = 1), written out here
    s = run_json(capsys, ["stiffness", *SEED002, "--torque", T1])
    d1 = 25 * 0.025 / math.cos(math.radians(26))
    fm_b = 2 * float(T1) / d1 / 2 / 0.24
    x = f_by * 1e-6 * s["c_gamma_beta"] * 1e9 / fm_b
    assert r["k_h_beta_iso"] == pytest.approx(1 + x / 2 if x <= 2 else math.sqrt(2 * x), rel=1e-12)
    # both helices of the mirror-symmetric pair carry half the load
    assert r["halves"]["L"]["load_share_mean"] == pytest.approx(0.5, abs=1e-12)
    assert r["mesh_stiffness_iso"] == pytest.approx(2 * s["k_mean_transverse"], rel=1e-12)


def test_perfect_pair_is_iso_stiffness_and_has_no_unloaded_error(capsys):
    r = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--no-extended-contact"])
    # x K = F at every phase: the mean approach is F/K̄ to second order in the ~9 % stiffness fluctuation
    assert r["mesh_stiffness_loaded"] == pytest.approx(r["mesh_stiffness_iso"], rel=0.01)
    assert r["unloaded"]["ste_pp_um"] == 0.0 and r["k_h_alpha"] == pytest.approx(1 / r["k_h_beta"], rel=1e-12)
    lo, hi = r["contact_window_base_pitches"]
    assert lo > -0.1 and hi < r["eps_alpha"] + 0.1 and r["premature_contact_mm"] < 0.1 * 81


@pytest.mark.slow      # ≈ 1.4 s: run in CI's selection
def test_spur_single_helix_pitch_draw_and_plot(capsys, tmp_path):
    png = tmp_path / "ste.png"
    spur = ["--z1", "25", "--z2", "32", "--mn", "0.005", "--beta-deg", "0", "--face-width", "0.05"]
    r = run_json(capsys, ["ste", *spur, "--torque", "500", "--slices", "6", "--positions", "8",
                          "--pitch-grade", "7", "--seed", "5", "--plot", str(png)])
    assert not r["herringbone"] and set(r["halves"]) == {"L"}
    assert r["n_cycles"] == 32 and r["pitch_deviations"]["pinion"]["seed"] == 5   # lcm(25, 32) = 800 > 400: max(z)
    assert r["pitch_deviations"]["gear"]["grade"] == 7 and png.stat().st_size > 10_000
    hel = run_json(capsys, ["ste", *SEED002, "--single-helix", "--torque", T1, *QUICK])
    assert set(hel["halves"]) == {"L"} and not hel["floating"]


def test_coupled_uses_the_fe_calibration(capsys):
    r = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--coupled", "--lead-crowning-um", "300"])
    u = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--lead-crowning-um", "300"])
    assert r["coupling_length_m"] == pytest.approx(1.9 * 0.025) and r["bending_share"] == 0.5
    assert u["coupling_length_m"] == 0.0
    assert r["ste_mean_um"] < u["ste_mean_um"]   # coupled teeth are stiffer against a crowned (local) load


def test_flank_file(capsys, tmp_path):
    f = tmp_path / "flanks.json"
    f.write_text(json.dumps([{"gear": "pinion", "half": "L", "tip_relief": 80e-6},
                             {"gear": "pinion", "half": "R", "tip_relief": 80e-6}]))
    a = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--flank-file", str(f)])
    b = run_json(capsys, ["ste", *SEED002, "--torque", T1, *QUICK, "--tip-relief-um", "80", "--modify", "pinion"])
    assert a["ste_loaded_um"] == pytest.approx(b["ste_loaded_um"], rel=1e-12)


@pytest.mark.parametrize("argv, expected", [
    (["--torque", "0"], "--torque = 0.0 is invalid: must be in (0, 1e+09] N·m"),
    (["--tip-relief-um", "-5"], "--tip-relief-um = -5.0 is invalid: must be in [0, 1000] µm"),
    (["--slices", "0"], "--slices = 0 is invalid: must be an integer in [1, 400]"),
    (["--tip-relief-um", "20", "--tip-relief-start-diameter-mm", "700"],
     "--tip-relief-start-diameter-mm = '700' is invalid: must give 2 value(s)"),
    (["--tip-relief-um", "20", "--tip-relief-start-diameter-mm", "900,700"],
     "--tip-relief-start-diameter-mm = 900.0 is invalid: must lie on the active profile of the pinion: ["),
    (["--tip-relief-um", "20", "--modify", "gear", "--tip-relief-start-roll-deg", "5",
      "--tip-relief-start-diameter-mm", "800"], "--tip-relief-start-roll-deg = '5' is invalid: give --tip-relief-start-diameter-mm or"),
    (["--end-relief-um", "5"], "--end-relief-length-mm = 0.0 is invalid: must be > 0 mm"),
    (["--pitch-grade", "13"], "--pitch-grade = 13 is invalid: must be an integer in [1, 11]"),
    (["--coupling-length-mm", "-1"], "--coupling-length-mm = -1.0 is invalid"),
    (["--bending-share", "1"], "--bending-share = 1.0 is invalid: must be in (0, 1)"),
    (["--cycles", "100000"], "--cycles = 100000 is invalid"),
    (["--beta-deg", "50"], "--beta-deg = 50.0 is invalid"),
])
def test_errors_name_the_option(argv, expected, capsys, tmp_path):
    png = tmp_path / "never.png"
    args = dict(zip(SEED002[::2], SEED002[1::2]))
    base = ["--torque", T1]
    for k in [a for a in argv if a in args]:   # an override of a gear argument replaces it
        args.pop(k)
    gear = [v for kv in args.items() for v in kv]
    assert main(["ste", *gear, *base, *QUICK, *argv, "--plot", str(png), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gearbox-mbs ste: error: " + expected), err
    assert not png.exists()


def test_flank_file_errors(capsys, tmp_path):
    for content, expected in (("[{\"gear\": \"pinion\", \"tip_relieff\": 1e-6}]", "--flank-file[0]"),
                              ("[{\"gear\": \"pinion\", \"tip_relief\": -1e-6}]", "--flank-file[0].tip_relief = -1e-06"),
                              ("{not json", "is not valid JSON"),
                              ("[{\"half\": \"R\"}]", None)):
        f = tmp_path / "f.json"
        f.write_text(content)
        argv = ["ste", *SEED002, "--torque", T1, *QUICK, "--flank-file", str(f)]
        if expected is None:   # an R half on a single helix
            argv.append("--single-helix")
            expected = "--flank-file[0].half = 'R' is invalid"
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and expected in err, err
