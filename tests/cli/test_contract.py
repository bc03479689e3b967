"""CLI ``geometry``/``stiffness``: the JSON contract for the seed pairs and one-line errors (exit 2) on bad input."""

import json
import math
import subprocess
import sys

import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.inputs.gears import GearPair, HelicalGear, HerringboneGear
from gearbox_mbs.inputs.material import Material

GEOMETRY_KEYS = {"alpha_t_deg", "d1", "d2", "db1", "db2", "da1", "da2", "center_distance", "eps_alpha", "eps_beta",
                 "eps_gamma", "beta_b_deg"}
STIFFNESS_KEYS = {"c_prime_th", "c_prime", "c_gamma_alpha", "c_gamma_beta", "k_mean"}

SEED002 = ["--z1", "25", "--z2", "32", "--mn", "0.025", "--beta-deg", "26", "--alpha-n-deg", "20", "--face-width", "0.24"]
# seed 001: m_n = 7 mm, β = 29.958°, 120 mm per helix; G3 (32) drives G2/G4 (197), which drive G1/G5 (105)
SEED001_32_197 = ["--z1", "32", "--z2", "197", "--mn", "0.007", "--beta-deg", "29.958", "--face-width", "0.12"]
SEED001_105_197 = ["--z1", "105", "--z2", "197", "--mn", "0.007", "--beta-deg", "29.958", "--face-width", "0.12"]
# seed 004: m = 4 mm, base helix 22.5° → β = asin(sin 22.5° / cos 20°) = 24.03°
BETA004 = f"{math.degrees(math.asin(math.sin(math.radians(22.5)) / math.cos(math.radians(20)))):.6f}"
SEED004_SP = ["--z1", "36", "--z2", "32", "--mn", "0.004", "--beta-deg", BETA004, "--face-width", "0.05"]
SEED004_RP = ["--z1", "32", "--z2", "100", "--mn", "0.004", "--beta-deg", BETA004, "--face-width", "0.05", "--internal"]


def run_json(capsys, args):
    rc = main(args + ["--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)  # exactly one JSON object on stdout


@pytest.mark.parametrize("pair", [SEED002, SEED001_32_197, SEED001_105_197, SEED004_SP, SEED004_RP])
def test_json_contract(capsys, pair):
    g = run_json(capsys, ["geometry"] + pair + ["--speed-rpm", "600"])
    assert GEOMETRY_KEYS | {"mesh_frequency_hz", "f_shaft1_hz", "f_shaft2_hz"} <= g.keys()
    assert g["mesh_frequency_hz"] == pytest.approx(int(pair[1]) * 10.0)  # z1 n / 60
    assert g["eps_gamma"] == pytest.approx(g["eps_alpha"] + g["eps_beta"])
    s = run_json(capsys, ["stiffness"] + pair + ["--torque", "1000"])
    assert STIFFNESS_KEYS <= s.keys()
    assert 5.0 < s["c_prime_th"] < 25.0  # N/(mm·µm): the physical range of steel spur/helical teeth
    assert s["c_gamma_beta"] == pytest.approx(0.85 * s["c_gamma_alpha"])


def test_seed001_mesh_frequency(capsys):
    g = run_json(capsys, ["geometry"] + SEED001_32_197 + ["--speed-rpm", "3000"])
    assert g["mesh_frequency_hz"] == pytest.approx(1600.0)  # 32 × 3000 / 60


BAD_CLI = [
    (["--z1", "2.5"], "--z1"),                       # non-integer teeth
    (["--z1", "3"], "--z1"),                         # too few teeth
    (["--beta-deg", "50"], "--beta-deg"),            # helix angle ≥ 45°
    (["--beta-deg", "-5"], "--beta-deg"),            # negative helix angle
    (["--alpha-n-deg", "5"], "--alpha-n-deg"),       # pressure angle out of 10…35°
    (["--mn", "0"], "--mn"),                         # zero module
    (["--mn", "nan"], "--mn"),                       # not finite
    (["--face-width", "-0.1"], "--face-width"),      # negative face width
    (["--center-distance", "0.70"], "--center-distance"),   # cannot mesh (interference)
    (["--center-distance", "0.83"], "contact ratio"),     # pulled apart: ε_α < 1
    (["--x1", "3"], "--x1"),                         # profile shift out of range
    (["--x1", "1.6"], "tip too thin"),               # pointed tip
    (["--z1", "8", "--beta-deg", "0"], "undercut"),  # undercut pinion
    (["--z1", "95", "--internal"], "internal"),      # ring with too few teeth more than the pinion
    (["--speed-rpm", "-10"], "--speed-rpm"),           # negative speed
]


@pytest.mark.parametrize("override,needle", BAD_CLI)
def test_bad_input_one_line_exit_2(capsys, override, needle):
    args = dict(zip(SEED002[::2], SEED002[1::2]))
    flags = []
    it = iter(override)
    for a in it:
        if a == "--internal":
            flags.append(a)
        else:
            args[a] = next(it)
    argv = ["geometry"] + [x for kv in args.items() for x in kv] + flags
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err


def test_bad_torque_for_stiffness(capsys):
    assert main(["stiffness"] + SEED002 + ["--torque", "-5"]) == 2
    assert "torque" in capsys.readouterr().err


def test_unknown_rack_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as e:
        main(["geometry"] + SEED002 + ["--rack", "Z"])
    assert e.value.code == 2


def test_no_traceback_from_a_real_process():
    r = subprocess.run([sys.executable, "-m", "gearbox_mbs", "geometry", "--z1", "x", "--z2", "32", "--mn", "0.025",
                        "--beta-deg", "26"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


KW = dict(normal_module=0.025, helix_angle=math.radians(26), face_width=0.24)


@pytest.mark.parametrize("make,field", [
    (lambda: GearPair(HelicalGear(25, hand=1, **KW), HelicalGear(32, hand=-1, **KW), backlash=-1e-4), "backlash"),
    (lambda: GearPair(HelicalGear(25, hand=1, **KW), HelicalGear(32, hand=1, **KW)), "gear.hand"),
    (lambda: GearPair(HelicalGear(25, hand=1, **KW), HelicalGear(32, hand=-1, **{**KW, "normal_module": 0.02})),
     "gear.normal_module"),
    (lambda: HerringboneGear(25, 0.025, 0.0, 0.24), "helix_angle"),
    (lambda: HerringboneGear(25, 0.025, math.radians(26), 0.24, gap_width=-0.01), "gap_width"),
    (lambda: HelicalGear(25, hand=2, **KW), "hand"),
    (lambda: Material(poisson_ratio=0.6), "poisson_ratio"),
    (lambda: HelicalGear(25, bore_diameter=0.7, **KW), "bore_diameter"),
    (lambda: HelicalGear(25, dedendum_coef=0.9, addendum_coef=1.0, **KW), "dedendum_coef"),
])
def test_parameter_errors_name_the_field(make, field):
    with pytest.raises(ParameterError) as e:
        make()
    assert e.value.field == field and field in str(e.value) and "\n" not in str(e.value)


def test_output_below_a_file_is_one_line_error(tmp_path, capsys):
    # an output path whose parent is a regular file (FileExistsError/NotADirectoryError from mkdir/open)
    # is a bad input: one line naming the path, exit 2, no traceback
    from gearbox_mbs.cli import main

    (tmp_path / "afile").write_text("x")
    rc = main(["frc", "--model", "sdof", "--zeta", "0.05", "--fm", "0.1", "--fa", "0.02", "--backlash", "1",
               "--quiet", "--plot", str(tmp_path / "afile" / "frc.png")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "afile" in err[0] and "Traceback" not in err[0]


def test_json_output_is_strict_json_without_nan(capsys):
    # strict JSON has no NaN/Infinity: a non-finite number in a command's result becomes null
    import json

    import numpy as np

    from gearbox_mbs.cli import emit_json

    emit_json({"a": float("nan"), "b": [1.0, np.float64(np.inf)], "c": np.array([2.0, np.nan]), "d": 3})
    out = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))
    assert out == {"a": None, "b": [1.0, None], "c": [2.0, None], "d": 3}


def test_spectrum_of_a_failed_run_says_so(tmp_path, capsys):
    # a results file whose run failed: the lines are still shown, with one warning naming the status and
    # the solver's message; --json carries the status (the text output used to crash without --plot)
    import json

    import numpy as np

    from gearbox_mbs.cli import main
    from gearbox_mbs.post.results import Results

    t = np.arange(2000) / 1e4
    x = 1e3 * np.cos(2 * np.pi * 250 * t)
    meta = {"mesh_frequency_hz": 250.0, "scenario": {"speed_rpm": 600.0}, "shaft_speed_ratios": {"input": 1.0},
            "status": "failed", "message": "Newton iteration did not converge (time reached 0.2 s of 1.5 s)"}
    path = Results(time=t, channels={"mesh_force.p-g.L": x}, metadata=meta, status="failed", stats={}).save(
        tmp_path / "f.npz")
    assert main(["spectrum", str(path)]) == 0
    io = capsys.readouterr()
    assert "'failed'" in io.err and "did not converge" in io.err and "1xGMF" in io.out
    assert main(["spectrum", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "failed"


def test_compare_with_a_failed_run_says_so(tmp_path, capsys):
    # the simulated side's status reaches the user (one warning line) instead of lines read silently
    import numpy as np

    from gearbox_mbs.cli import main
    from gearbox_mbs.post.results import Results

    t = np.arange(4000) / 1e4
    x = 1e3 * np.cos(2 * np.pi * 250 * t)
    meta = {"mesh_frequency_hz": 250.0, "scenario": {"speed_rpm": 600.0}, "shaft_speed_ratios": {"input": 1.0},
            "status": "interrupted", "message": "interrupted by the user (SIGINT) at t = 0.4 s of 1.5 s"}
    sim = Results(time=t, channels={"mesh_force.p-g.L": x}, metadata=meta, status="interrupted", stats={}).save(
        tmp_path / "s.npz")
    main(["compare", str(sim), str(sim), "--out", str(tmp_path / "cmp")])
    err = capsys.readouterr().err
    assert "'interrupted'" in err and "SIGINT" in err


def test_gear_internal_flag_must_be_a_bool():
    from gearbox_mbs.catalog.gearboxes import seed002_gears
    import dataclasses

    from gearbox_mbs.errors import ParameterError
    g = seed002_gears.gear_pair().pinion
    with pytest.raises(ParameterError, match="internal"):
        dataclasses.replace(g, internal="no")
