"""Simulated vs measured spectra line by line, and the `spectrum`/`compare` commands, on synthetic gear signals."""

import csv
import json

import numpy as np
import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.post.compare import compare_signals, match_peaks
from gearbox_mbs.post.field_data import MeasuredSignal
from gearbox_mbs.io import save_npz_atomic
from gearbox_mbs.post.signal import Peak

FS = 5000.0
T_END = 4.0          # [s] record; 0.5 s ramp then 3.5 s steady
Z1, Z2 = 25, 32
RPM = 600.0
F1 = RPM / 60.0
F2 = F1 * Z1 / Z2
GMF = Z1 * F1
LINES = {"1xGMF": (GMF, 1.0), "2xGMF": (2 * GMF, 0.3), "1xGMF+1xf2": (GMF + F2, 0.12),
         "1xGMF-1xf2": (GMF - F2, 0.1), "1xf2": (F2, 0.2)}


def gear_record(speed_factor=1.0, gain=1.0, extra=(), t=None, seed=0):
    """Lines of LINES at speed × speed_factor, amplitude × gain, after a 0.5 s ramp; small noise."""
    t = np.arange(int(FS * T_END)) / FS if t is None else t
    x = np.zeros_like(t)
    for f, a in [*LINES.values(), *extra]:
        x += gain * a * np.cos(2 * np.pi * f * speed_factor * t + 0.1 * f)
    x *= np.clip(t / 0.5, 0, 1)
    return t, x + np.random.default_rng(seed).normal(0, 1e-3, t.size)


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_match_by_label_across_operating_points():
    # the measured run at 0.5 % higher speed and half the level: every line reads Δf = −0.5 % (relative to the
    # measured frequency: 1/1.005 − 1) and ΔL = +6.02 dB
    t, xs = gear_record()
    _, xm = gear_record(speed_factor=1.005, gain=0.5, seed=1)
    sim, meas = MeasuredSignal("sim", xs, FS, "m/s^2"), MeasuredSignal("meas", xm, FS, "m/s^2")
    shafts = {"f1": F1, "f2": F2}
    c = compare_signals(sim, meas, mesh_frequency_hz=GMF, shaft_frequencies_hz=shafts,
                        meas_mesh_frequency_hz=GMF * 1.005,
                        meas_shaft_frequencies_hz={k: v * 1.005 for k, v in shafts.items()},
                        t_start_s=0.5, meas_t_start_s=0.5)
    rows = {r["label"]: r for r in c.rows() if r["matched"]}
    assert set(LINES) <= set(rows)
    for lab, r in rows.items():
        if lab not in LINES:
            continue
        # refined peaks are exact to ~1e-5 bin; noise 1e-3 on 0.1 lines moves levels by < 0.01 dB
        assert r["frequency_error_pct"] == pytest.approx(100 * (1 / 1.005 - 1), abs=1e-3)
        assert r["level_difference_db"] == pytest.approx(20 * np.log10(2.0), abs=0.02)
        assert r["meas_label"] == lab


@pytest.mark.slow      # ≈ 7 s under load: outside the default suite's budget, run in CI's selection
def test_normalisation_removes_a_gain_and_rms_is_the_analytic_one():
    t, xs = gear_record()
    _, xm = gear_record(gain=0.25, seed=2)
    sim, meas = MeasuredSignal("sim", xs, FS), MeasuredSignal("meas", xm, FS)
    for mode in ("gmf", "rms"):
        c = compare_signals(sim, meas, mesh_frequency_hz=GMF, shaft_frequencies_hz={"f2": F2},
                            t_start_s=0.5, meas_t_start_s=0.5, normalise=mode)
        # same shape → 0 dB at every line that stands above the noise on both sides (a row may pair a line
        # with noise on one side: flagged below_floor, its level difference is not a finding)
        db = [r["level_difference_db"] for r in c.rows() if r["matched"] and not r["below_floor"]]
        assert len(db) >= len(LINES) and max(map(abs, db)) < 0.02
    c = compare_signals(sim, meas, mesh_frequency_hz=GMF, t_start_s=0.5, meas_t_start_s=0.5, normalise="gmf")
    assert c.sim_scale == pytest.approx(1.0, rel=1e-3) and c.meas_scale == pytest.approx(0.25, rel=1e-3)
    c = compare_signals(sim, meas, t_start_s=0.5, meas_t_start_s=0.5, normalise="rms")
    # RMS of a sum of sines = sqrt(Σ A²/2) (3.5 s is not a whole number of 7.8125 Hz periods: < 0.1 %)
    assert c.sim_scale == pytest.approx(np.sqrt(sum(a ** 2 / 2 for _, a in LINES.values())), rel=2e-3)
    with pytest.raises(ValueError, match="normalise.*mesh frequency"):
        compare_signals(sim, meas, normalise="gmf")


def test_unmatched_lines_are_reported_on_their_side():
    sim = [Peak(250.0, 1.0, label="1xGMF"), Peak(100.0, 0.1)]
    meas = [Peak(250.2, 0.5, label="1xGMF"), Peak(137.0, 0.2), Peak(100.3, 0.05)]
    rows = match_peaks(sim, meas, tol_hz=0.5)
    assert [(r.sim_frequency_hz, r.meas_frequency_hz) for r in rows] == [(100.0, 100.3), (250.0, 250.2),
                                                                         (None, 137.0)]
    assert rows[0].level_difference_db == pytest.approx(20 * np.log10(2.0))
    assert rows[1].frequency_error_hz == pytest.approx(-0.2)
    tight = match_peaks(sim, meas, tol_hz=0.1)          # 0.3 Hz apart: no longer the same line
    assert [(r.sim_frequency_hz, r.meas_frequency_hz) for r in tight] == [(250.0, 250.2), (100.0, None),
                                                                          (None, 100.3), (None, 137.0)]


def test_overlay_figure():
    t, xs = gear_record()
    c = compare_signals(MeasuredSignal("s", xs, FS), MeasuredSignal("m", 0.5 * xs, FS), mesh_frequency_hz=GMF)
    fig = c.figure()
    assert len(fig.axes[0].lines) >= 2


# -------------------------------------------------------------------------------------------------- CLI
@pytest.fixture()
def files(tmp_path):
    t, xs = gear_record(extra=[(26.91, 0.15)])
    sim = tmp_path / "sim.npz"
    save_npz_atomic(sim, {"time": t, "housing_acc.seat.x": xs, "mesh_force.pinion-gear.L": 1e4 * xs},
                    {"scenario": "synthetic"})
    _, xm = gear_record(gain=1e3, seed=4)   # measured in mm/s²
    meas = tmp_path / "meas.csv"
    meas.write_text("acc_mm_s2\n" + "\n".join(f"{v:.10g}" for v in xm) + "\n")
    return sim, meas


def test_spectrum_cli_json_labels(files, capsys):
    sim, _ = files
    rc = main(["spectrum", str(sim), "--teeth", "25", "--speed-rpm", "600", "--mate-teeth", "32",
               "--t-start", "0.5", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["channel"] == "housing_acc.seat.x" and out["mesh_frequency_hz"] == pytest.approx(250.0)
    labels = {p["label"]: p for p in out["peaks"]}
    assert labels["1xGMF"]["amplitude"] == pytest.approx(1.0, rel=1e-3)
    assert labels["1xGMF-1xf2"]["frequency_hz"] == pytest.approx(GMF - F2, abs=1e-3)
    assert any(p["label"] is None and abs(p["frequency_hz"] - 26.91) < 0.01 for p in out["peaks"])


def test_spectrum_cli_table_and_plot(files, capsys, tmp_path):
    _, meas = files
    png = tmp_path / "s.png"
    rc = main(["spectrum", str(meas), "--fs", "5000", "--teeth", "25", "--speed-rpm", "600", "--plot", str(png)])
    assert rc == 0 and png.stat().st_size > 1000
    assert "1xGMF" in capsys.readouterr().out


@pytest.mark.parametrize("argv, msg", [
    (["--teeth", "25"], "give both --teeth"),
    (["--channel", "nope"], "unknown channel 'nope'"),
    (["--speed-rpm", "-3", "--teeth", "25"], "--speed-rpm"),
])
def test_spectrum_cli_bad_input_exit_2_one_line(files, capsys, argv, msg):
    sim, _ = files
    assert main(["spectrum", str(sim), *argv]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1


def test_spectrum_cli_missing_fs_and_missing_file(files, capsys, tmp_path):
    _, meas = files
    assert main(["spectrum", str(meas)]) == 2
    err = capsys.readouterr().err
    assert "missing sampling rate" in err and err.count("\n") == 1
    assert main(["spectrum", str(tmp_path / "none.csv")]) == 2
    assert "none.csv" in capsys.readouterr().err


@pytest.mark.slow      # ≈ 5 s under load: outside the default suite's budget, run in CI's selection
def test_compare_cli_writes_table_and_overlay(files, capsys, tmp_path):
    sim, meas = files
    out = tmp_path / "cmp"
    rc = main(["compare", str(sim), str(meas), "--fs", "5000", "--measured-scale", "1e-3", "--teeth", "25",
               "--speed-rpm", "600", "--mate-teeth", "32", "--t-start", "0.5", "--measured-t-start", "0.5",
               "--out", str(out), "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert (out / "compare_overlay.png").stat().st_size > 1000
    with open(out / "compare_table.csv") as fh:
        rows = list(csv.DictReader(fh))
    gmf = next(r for r in rows if r["label"] == "1xGMF")
    # the measured file is the same lines in mm/s², scaled back to m/s² → 0 dB, 0 Hz
    assert float(gmf["level_difference_db"]) == pytest.approx(0.0, abs=0.01)
    assert float(gmf["frequency_error_hz"]) == pytest.approx(0.0, abs=1e-3)
    assert res["n_matched"] >= len(LINES)
    assert main(["compare", str(sim), str(meas), "--out", str(out)]) == 2
    assert "missing sampling rate" in capsys.readouterr().err
    assert main(["compare", str(sim), str(meas), "--fs", "5000", "--normalise", "gmf", "--out", str(out)]) == 2
    assert "mesh frequency" in capsys.readouterr().err


@pytest.mark.slow      # ≈ 3 s under load: outside the default suite's budget, run in CI's selection
def test_spectrum_cli_estimates_the_running_speed_of_a_measured_file(tmp_path, capsys):
    # recorded at 597 rpm, nominal 600 rpm: with the nominal speed kept (--speed-exact) 1xGMF sits 1.25 Hz
    # (5 bins) below 250 Hz and is not explained; by default the speed is estimated from the gear lines
    # (±2 %) and every line gets its label. Reference: the synthetic speed (independent).
    t, x = gear_record(speed_factor=597.0 / 600.0)
    p = tmp_path / "m.npz"
    save_npz_atomic(p, {"time": t, "housing_acc.seat.x": x})
    base = ["spectrum", str(p), "--teeth", "25", "--speed-rpm", "600", "--mate-teeth", "32", "--t-start", "0.5",
            "--json"]
    for exact in (["--speed-exact"], ["--speed-tolerance", "0"]):
        assert main([*base, *exact]) == 0
        out = json.loads(capsys.readouterr().out)
        assert "1xGMF" not in {q["label"] for q in out["peaks"]}
        assert out["speed_rpm"] == 600.0 and out["speed_source"] == "nominal"
    assert main(base) == 0
    out = json.loads(capsys.readouterr().out)
    # noise 1e-3 on lines of 0.1–1 over 3.5 s: the least-squares speed is good to ~1e-7 relative; 0.005 % is
    # the acceptance band (3e-2 rpm)
    assert out["speed_rpm"] == pytest.approx(597.0, abs=3e-2)
    assert out["speed_source"] == "estimated" and out["speed_rpm_nominal"] == 600.0
    assert 0 < out["speed_rpm_std"] < 3e-3
    got = {q["label"]: q for q in out["peaks"]}
    assert set(LINES) <= set(got)
    assert got["1xGMF"]["order"] == pytest.approx(25.0, abs=1e-6)
    # the gear-line table: every expected line, amplitudes of the synthetic lines within 0.5 %
    table = {r["label"]: r for r in out["lines"]}
    for lab, (_, a) in LINES.items():
        assert table[lab]["amplitude"] == pytest.approx(a, rel=5e-3)
        assert not table[lab]["below_floor"] and table[lab]["snr_db"] > 30
    assert table["1xGMF+3xf1"]["below_floor"]         # not in the record: at the noise floor


def test_spectrum_cli_waterfall_with_speed_channel(tmp_path, capsys):
    # run-up 5 → 6 Hz of the pinion (speed channel in rad/s, as in the results contract)
    t = np.arange(int(4 * FS)) / FS
    phase = 2 * np.pi * (5.0 * t + 0.125 * t ** 2)
    p = tmp_path / "runup.npz"
    save_npz_atomic(p, {"time": t, "housing_acc.seat.x": np.cos(Z1 * phase),
                        "speed.input": 2 * np.pi * (5.0 + 0.25 * t)})
    png = tmp_path / "w.png"
    assert main(["spectrum", str(p), "--waterfall", str(png), "--segment", "0.25", "--speed-channel",
                 "speed.input", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["waterfall"] == str(png) and png.stat().st_size > 1000
    assert main(["spectrum", str(p), "--waterfall", str(png), "--segment", "9"]) == 2
    assert "--segment" in capsys.readouterr().err


def test_results_metadata_supplies_operating_point_and_steady_start(tmp_path, capsys):
    # the results contract's metadata (as Simulation writes it) replaces --teeth/--speed-rpm/--t-start
    t, x = gear_record()
    p = tmp_path / "r.npz"
    save_npz_atomic(p, {"time": t, "mesh_force.pinion-gear.L": x},
                    {"mesh_frequency_hz": GMF, "scenario": {"speed_rpm": RPM, "steady_start": 0.5},
                     "shaft_speed_ratios": {"input": 1.0, "output": -Z1 / Z2}, "steady_start": 0.5})
    assert main(["spectrum", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["t_start_s"] == 0.5 and out["shaft_names"] == {"f1": "input", "f2": "output"}
    assert out["shaft_frequencies_hz"]["f2"] == pytest.approx(F2)
    got = {q["label"]: q for q in out["peaks"]}
    assert set(LINES) <= set(got)
    # the ramp is excluded: the steady 1xGMF amplitude is read, not a ramp-diluted one
    assert got["1xGMF"]["amplitude"] == pytest.approx(1.0, rel=1e-3)


def test_compare_cli_text_with_no_matched_line_and_bad_tol(tmp_path, capsys):
    """Disjoint spectra (100 Hz vs 300 Hz, no gear lines): the table prints '-' for the RMS level
    difference (was a ValueError in the formatter); a negative --tol is one stderr line, exit 2."""
    t = np.arange(int(FS)) / FS
    a, b = tmp_path / "a.npz", tmp_path / "b.csv"
    save_npz_atomic(a, {"time": t, "housing_acc.seat.x": np.sin(2 * np.pi * 100.0 * t)}, {"scenario": "synthetic"})
    b.write_text("x\n" + "\n".join(f"{v:.10g}" for v in np.sin(2 * np.pi * 300.0 * t)) + "\n")
    base = ["compare", str(a), str(b), "--fs", str(FS), "--out", str(tmp_path / "cmp")]
    assert main(base) == 0
    assert "0 matched lines; RMS level difference - dB" in capsys.readouterr().out
    assert main([*base, "--tol", "-1"]) == 2
    err = capsys.readouterr().err
    assert "tol_hz" in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------------- by order, quantities, identity
def rig_record(z, rpm, fs, t_end, amps, gain=1.0, seed=0, noise=1e-3):
    """Gear lines of a rig with a z-tooth gear at rpm: {label: amplitude} with labels kxGMF, kxGMF±mxf1, mxf1."""
    t = np.arange(int(fs * t_end)) / fs
    f1 = rpm / 60.0
    x = np.random.default_rng(seed).normal(0.0, noise, t.size)
    for lab, a in amps.items():
        f = eval(lab.replace("xGMF", f"*{z * f1}").replace("xf1", f"*{f1}"))   # "2xGMF-1xf1" → 2*GMF-1*f1
        x += gain * a * np.cos(2 * np.pi * f * t + 0.3 * f)
    return t, x


RIG_LINES = {"1xGMF": 1.0, "2xGMF": 0.4, "6xGMF": 0.05, "1xGMF-1xf1": 0.1, "2xGMF-1xf1": 0.08, "1xf1": 0.2}


@pytest.mark.slow      # two compares of a 3 s, 25.6 kHz record: ≈ 5 s
def test_compare_by_order_across_two_rigs_and_no_match_across_labels(tmp_path, capsys):
    # simulation: 25 teeth at 600 rpm (GMF 250 Hz, 5 kHz sampling); measurement: 23 teeth at 1999.84 rpm
    # (GMF 766.6 Hz, 25.6 kHz), nominal 2000 rpm, the same lines at 1/4 of the level. The measured 2×GMF − f1
    # (1499.9 Hz) sits next to the simulated 6×GMF (1500 Hz): paired by frequency they matched; by label and
    # order each meets its own. Reference: the synthetic lines (independent).
    import scipy.io
    ts, xs = rig_record(25, 600.0, 5000.0, 3.0, RIG_LINES)
    tm, xm = rig_record(23, 1999.84, 25600.0, 3.0, RIG_LINES, gain=0.25, seed=1)
    sim, meas = tmp_path / "sim.npz", tmp_path / "meas.mat"
    save_npz_atomic(sim, {"time": ts, "housing_acc.seat.x": xs}, {"scenario": "synthetic"})
    scipy.io.savemat(meas, {"acc": {"data": 1e3 * xm, "fs": 25600.0, "unit": "mm/s^2"}})
    out = tmp_path / "cmp"
    base = ["compare", str(sim), str(meas), "--teeth", "25", "--speed-rpm", "600", "--measured-teeth", "23",
            "--measured-speed-rpm", "2000", "--out", str(out), "--json"]
    assert main([*base, "--speed-exact"]) == 0
    exact = {r["label"]: r for r in json.loads(capsys.readouterr().out)["rows"] if r["matched"]}
    # at the nominal 2000 rpm the measured lines are read 0.008 % off their frequency (0.18 bin at 1×GMF:
    # the Hann-weighted fit reads |W(0.18)| ≈ 0.987 of it, −0.11 dB; 1.1 bin at 6×GMF: lost in the noise)
    assert exact["1xGMF"]["level_difference_db"] - 20 * np.log10(4.0) > 0.08
    assert main(base) == 0
    res = json.loads(capsys.readouterr().out)
    # … estimated from its lines: within 0.005 % (the noise allows ~1e-6 relative)
    assert res["measured"]["speed_rpm"] == pytest.approx(1999.84, rel=5e-5)
    assert res["measured"]["speed_source"] == "estimated" and res["by_order"]
    assert any("mm/s^2 converted to m/s^2" in n for n in res["notices"])
    rows = {r["label"]: r for r in res["rows"] if r["matched"] and not r["below_floor"]}
    assert set(RIG_LINES) <= set(rows)
    for lab in RIG_LINES:
        r = rows[lab]
        assert r["meas_label"] == lab
        # orders of each side's own GMF: k×GMF at order k on both; a shaft line m×f1 at m/z, so the two rigs
        # differ by m(1/25 − 1/23) there (analytic); 12.04 dB from the level (fit amplitudes good to ~1e-4)
        m = int(lab.split("-")[1][0]) if "-" in lab else (int(lab[0]) if lab.endswith("xf1") else 0)
        assert r["order_error"] == pytest.approx(m * (1 / 23 - 1 / 25) if "-" in lab else
                                                 m * (1 / 25 - 1 / 23), abs=1e-6)
        assert r["level_difference_db"] == pytest.approx(20 * np.log10(4.0), abs=0.01)
    assert not any(r["label"] == "6xGMF" and r["meas_label"] == "2xGMF-1xf1" for r in res["rows"])


def test_force_is_not_compared_with_an_acceleration_unless_asked(tmp_path, capsys):
    t, x = gear_record()
    force, acc = MeasuredSignal("F", 1e4 * x, FS, "N"), MeasuredSignal("a", x, FS, "m/s^2")
    with pytest.raises(ValueError, match=r"quantities = .*a force is not compared with a acceleration"):
        compare_signals(force, acc, mesh_frequency_hz=GMF, t_start_s=0.5, meas_t_start_s=0.5)
    c = compare_signals(force, acc, mesh_frequency_hz=GMF, t_start_s=0.5, meas_t_start_s=0.5, normalise="gmf",
                        allow_mixed_quantities=True)
    assert any("comparing a force" in n for n in c.notices)
    p = tmp_path / "r.npz"
    save_npz_atomic(p, {"time": t, "mesh_force.pinion-gear.L": 1e4 * x, "housing_acc.seat.x": x},
                    {"mesh_frequency_hz": GMF, "scenario": {"speed_rpm": RPM}, "steady_start": 0.5})
    base = ["compare", str(p), str(p), "--channel", "mesh_force.pinion-gear.L", "--measured-channel",
            "housing_acc.seat.x", "--out", str(tmp_path / "o")]
    assert main(base) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--allow-mixed-quantities" in err
    assert main([*base, "--allow-mixed-quantities", "--normalise", "gmf", "--json"]) == 0


@pytest.mark.slow      # ≈ 3 s under load: outside the default suite's budget, run in CI's selection
@pytest.mark.parametrize("kind", ["results", "measured"])
def test_a_file_compared_with_itself_gives_identical_lines_and_0_db_exactly(tmp_path, capsys, kind):
    # an identity: both sides go through the same analysis (same window, same speed estimate, same fit)
    t, x = gear_record(speed_factor=0.999)
    if kind == "results":
        p = tmp_path / "r.npz"
        save_npz_atomic(p, {"time": t, "housing_acc.seat.x": x},
                        {"mesh_frequency_hz": GMF * 0.999, "scenario": {"speed_rpm": RPM * 0.999},
                         "shaft_speed_ratios": {"input": 1.0, "output": -Z1 / Z2}, "steady_start": 0.5})
        extra = []
    else:
        p = tmp_path / "m.csv"
        p.write_text("time,acc [m/s^2]\n" + "\n".join(f"{a:.9f},{b:.12g}" for a, b in zip(t, x)) + "\n")
        extra = ["--teeth", "25", "--speed-rpm", "600", "--mate-teeth", "32", "--t-start", "0.5",
                 "--measured-t-start", "0.5"]
    assert main(["compare", str(p), str(p), *extra, "--out", str(tmp_path / "o"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    matched = [r for r in res["rows"] if r["matched"]]
    assert len(matched) >= len(LINES) and all(r["matched"] for r in res["rows"])
    for r in matched:
        assert r["level_difference_db"] in (0.0, None) and r["frequency_error_hz"] == 0.0
        assert r["sim_amplitude"] == r["meas_amplitude"] and r["label"] == r["meas_label"]
    assert res["sim"]["speed_rpm"] == res["measured"]["speed_rpm"]
    assert res["sim"]["t_start_s"] == res["measured"]["t_start_s"] == 0.5   # each file's own steady start
