"""``gearbox-mbs modes | campbell | harmonic``: the JSON contract (docs/architecture.md), the outputs they
write, and one-line errors naming the option (test size, a coarse static grid to stay fast)."""

import json

import numpy as np
import pytest

from gearbox_mbs.cli import main

FAST = ["baseline", "--level", "test", "--points-per-cycle", "16"]


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_modes_json_contract_and_outputs(capsys, tmp_path):
    vtu, png = tmp_path / "modes.vtu", tmp_path / "modes.png"
    out = _json(capsys, ["modes", *FAST, "--n", "6", "--vtu", str(vtu), "--plot", str(png), "--json"])
    assert len(out["f_hz"]) == len(out["damping_ratio"]) == len(out["energy_shares"]) == 6
    assert out["f_hz"] == sorted(out["f_hz"])
    for sh in out["energy_shares"]:
        assert sum(sh.values()) == pytest.approx(1.0, abs=1e-9)      # shares of one mode add up to 1
    i = int(np.argmin(np.abs(np.array(out["f_hz"]) - 41.0)))
    assert out["spring"][i] == "bearing:input-fixed/axial"
    assert png.stat().st_size > 0
    import meshio

    m = meshio.read(vtu)
    assert "mode_01" in m.point_data and m.point_data["mode_01"].shape[1] == 3


def test_campbell_json_contract(capsys):
    out = _json(capsys, ["campbell", *FAST, "--speed-max-rpm", "1200", "--speeds", "3", "--n", "4", "--json"])
    assert out["speed_rpm"] == [0.0, 600.0, 1200.0]
    assert np.array(out["f_hz"]).shape == (3, 4)
    for c in out["crossings"]:
        # a crossing lies on its excitation order line and between the speeds computed
        assert c["f_hz"] == pytest.approx(c["order"] * c["speed_rpm"] / 60.0, rel=1e-12)
        assert 0.0 <= c["speed_rpm"] <= 1200.0
        assert isinstance(c["dominant"], str) and 0.0 < c["share"] <= 1.0


@pytest.mark.slow      # ≈ 7 s under load: outside the default suite's budget, run in CI's selection
def test_harmonic_json_contract(capsys, tmp_path):
    png, cmap = tmp_path / "cuts.png", tmp_path / "map.png"
    out = _json(capsys, ["harmonic", *FAST, "--speed-min-rpm", "300", "--speed-max-rpm", "900", "--n", "3",
                         "--plot", str(png), "--map", str(cmap), "--json"])
    assert out["speed_rpm"] == [300.0, 600.0, 900.0]
    ch = out["channels"]
    for name in ("mesh_force.pinion-gear.L", "dte.pinion-gear.R", "bearing_force.input-fixed.z", "torque.input"):
        assert set(ch[name]) == {"1xGMF", "2xGMF", "3xGMF", "4xGMF"}
        assert len(ch[name]["1xGMF"]) == 3
    assert len(out["contact_lost"]) == 3
    assert png.stat().st_size > 0 and cmap.stat().st_size > 0


@pytest.mark.parametrize("argv, expected", [
    (["modes", "--speed-rpm", "-5"], "--speed-rpm = -5.0 is invalid: must be in (0, 100000] r/min"),
    (["modes", "--n", "0"], "--n = 0 is invalid: must be an integer in [1, 500]"),
    (["modes", "--vtu", "x.txt"], "--vtu = 'x.txt' is invalid: must be a .vtu file name"),
    (["campbell", "--speed-max-rpm", "0"], "--speed-max-rpm = 0.0 is invalid: must be in (0, 100000] r/min"),
    (["campbell", "--speed-max-rpm", "900", "--speeds", "1"], "--speeds = 1 is invalid"),
    (["harmonic", "--speed-min-rpm", "900", "--speed-max-rpm", "300"],
     "--speed-max-rpm = 300.0 is invalid: must be ≥ --speed-min-rpm = 900.0 r/min"),
    (["harmonic", "--speed-min-rpm", "300", "--speed-max-rpm", "900", "--erp-map", "e.png"],
     "--erp-map is invalid with --housing rigid"),
    (["modes", "--points-per-cycle", "2"], "--points-per-cycle = 2 is invalid"),
])
def test_errors_are_one_line_naming_the_option(argv, expected, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cmd, rest = argv[0], argv[1:]
    assert main([cmd, "baseline", "--level", "test", *rest, "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err, err
    assert not list(tmp_path.iterdir())                     # nothing written
