"""`gearbox-mbs spectrum`: Welch averaging and the envelope spectrum on the command line, several channels at
once, and the order analysis of a run-up without a tacho (speed profile from the data), on synthetic records
whose lines, modulations and speeds are known (the references; independent of the code)."""

import json

import numpy as np
import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.io import save_npz_atomic

FS = 5000.0
Z1, Z2 = 25, 32
F1 = 10.0                 # pinion 600 rpm
F2 = F1 * Z1 / Z2
GMF = Z1 * F1             # 250 Hz


def write(tmp_path, channels, name="rec.npz"):
    t = np.arange(next(iter(channels.values())).size) / FS
    p = tmp_path / name
    save_npz_atomic(p, {"time": t, **channels})
    return p


def run_json(capsys, argv):
    rc = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def plt_image_shape(path):
    """(height, width) [px] of a written PNG."""
    import matplotlib.image
    return matplotlib.image.imread(str(path)).shape[:2]


def one_line_error(capsys, argv, *expected):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    for text in expected:
        assert text in err, err


@pytest.fixture()
def am_record(tmp_path):
    # 1×GMF amplitude-modulated by the pinion, A(1 + μ cos 2πf1 t) cos 2πGMF t (sidebands μA/2 at GMF ± f1), a
    # 2×GMF line, noise σ = 0.01; 4 s
    t = np.arange(int(4 * FS)) / FS
    a, mu = 1.0, 0.3
    x = a * (1 + mu * np.cos(2 * np.pi * F1 * t + 0.4)) * np.cos(2 * np.pi * GMF * t) \
        + 0.3 * np.cos(2 * np.pi * 2 * GMF * t + 1.0) + np.random.default_rng(1).normal(0.0, 0.01, t.size)
    return write(tmp_path, {"acc": x, "acc2": 0.5 * x}), a, mu


GEAR = ["--teeth", str(Z1), "--speed-rpm", "600", "--speed-exact", "--fmax", "600"]


def test_welch_block_reads_the_lines_and_states_its_segments(am_record, capsys):
    # segments of 0.5 s (2500 samples) overlapping by half in 4 s: (20000 − 2500)/1250 + 1 = 15 segments; a
    # stationary line reads its amplitude in the RMS average of the segment spectra (the GMF line 1.0, its
    # sidebands μA/2 = 0.15, 2×GMF 0.3); white noise σ has the one-sided PSD 2σ²/fs (the median of 15 averaged
    # bins lies within ≈ 3 % of the mean: χ² with ≈ 28 degrees of freedom)
    p, a, mu = am_record
    out = run_json(capsys, ["spectrum", str(p), "--channel", "acc", *GEAR, "--welch", "0.5"])
    w = out["welch"]
    assert (w["n_per_segment"], w["overlap"], w["n_segments"]) == (2500, 0.5, 15)
    assert w["segment_s"] == 0.5 and w["df_hz"] == pytest.approx(2.0) and w["window"] == "hann"
    assert w["enbw_hz"] == pytest.approx(1.5 * 2.0, rel=1e-3)            # Hann: 1.5 bins
    got = {r["label"]: r for r in w["peaks"]}
    for lab, amp in (("1xGMF", a), ("1xGMF-1xf1", mu * a / 2), ("1xGMF+1xf1", mu * a / 2), ("2xGMF", 0.3)):
        assert got[lab]["amplitude"] == pytest.approx(amp, rel=5e-3)
    assert w["psd_median"] == pytest.approx(2 * 0.01 ** 2 / FS, rel=0.06)
    assert main(["spectrum", str(p), "--channel", "acc", "--welch-overlap", "0.3"]) == 2
    assert "--welch-overlap" in capsys.readouterr().err
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc", "--welch", "9"], "--welch = 9.0 is invalid")
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc", "--welch", "0.5", "--welch-overlap", "1"],
                   "--welch-overlap = 1.0 is invalid")


def test_envelope_of_the_band_around_a_gmf_harmonic_reads_the_modulation(am_record, capsys):
    # the envelope of 1×GMF ± GMF/2 is A(1 + μ cos 2πf1 t): its line at f1 reads A·μ = 0.3 (identity); the
    # same from the band given in Hz
    p, a, mu = am_record
    out = run_json(capsys, ["spectrum", str(p), "--channel", "acc", *GEAR, "--envelope-gmf", "1"])
    e = out["envelope"]
    assert e["band_hz"] == [GMF / 2, 1.5 * GMF] and e["gmf_harmonic"] == 1 and e["bandwidth_hz"] == GMF
    lines = {r["label"]: r for r in e["lines"]}
    assert lines["1xf1"]["amplitude"] == pytest.approx(a * mu, rel=5e-3) and lines["1xf1"]["order"] == 1.0
    assert lines["2xf1"]["below_floor"]                                   # a pure AM has no 2nd harmonic
    assert e["envelope_mean"] == pytest.approx(a, rel=5e-3)
    assert {r["label"] for r in e["peaks"]} >= {"1xf1"}
    out = run_json(capsys, ["spectrum", str(p), "--channel", "acc", *GEAR, "--envelope-band", "200,300"])
    lines = {r["label"]: r for r in out["envelope"]["lines"]}
    assert lines["1xf1"]["amplitude"] == pytest.approx(a * mu, rel=5e-3)
    # --plot draws the envelope spectrum beside the spectrum (a second, narrower panel)
    png = p.parent / "env.png"
    run_json(capsys, ["spectrum", str(p), "--channel", "acc", *GEAR, "--envelope-gmf", "1", "--plot", str(png)])
    h, w = plt_image_shape(png)
    assert w / h == pytest.approx(16 / 4.8, rel=0.02)
    for argv, msg in ((["--envelope-gmf", "10"], "--envelope-gmf = 10 is invalid"),
                      (["--envelope-band", "300,200"], "--envelope-band = '300,200' is invalid"),
                      (["--envelope-band", "200,3000"], "below Nyquist"),
                      (["--envelope-width", "50"], "--envelope-width"),
                      (["--envelope-gmf", "1", "--envelope-band", "1,2"], "--envelope-band")):
        one_line_error(capsys, ["spectrum", str(p), "--channel", "acc", *GEAR, *argv], msg)
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc", "--envelope-gmf", "1"], "needs the gear")


def test_several_channels_give_one_table_each_and_one_channel_keeps_its_json(am_record, capsys, tmp_path):
    p, a, _ = am_record
    single = run_json(capsys, ["spectrum", str(p), "--channel", "acc2", *GEAR])
    assert "channels" not in single and single["channel"] == "acc2"
    both = run_json(capsys, ["spectrum", str(p), "--channel", "acc,acc2", *GEAR])
    assert both["channel_names"] == ["acc", "acc2"] and [c["channel"] for c in both["channels"]] == ["acc", "acc2"]
    gmf = [{r["label"]: r for r in c["lines"]}["1xGMF"]["amplitude"] for c in both["channels"]]
    assert gmf[0] == pytest.approx(a, rel=5e-3) and gmf[1] == pytest.approx(0.5 * a, rel=5e-3)
    assert both["channels"][1] == single                       # each table is the single-channel one
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc,acc"], "no empty or repeated name")
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc,nope"], "unknown channel 'nope'")
    one_line_error(capsys, ["spectrum", str(p), "--channel", "acc,acc2", "--waterfall", str(tmp_path / "w.png")],
                   "--waterfall")


@pytest.mark.slow      # ≈ 2 s under load: a two-panel figure
def test_several_channels_text_and_figure_with_the_welch_average(am_record, capsys, tmp_path):
    p, _, _ = am_record
    png = tmp_path / "two.png"
    assert main(["spectrum", str(p), "--channel", "acc,acc2", *GEAR, "--welch", "0.5", "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert text.count("channel 'acc") == 2 and text.count("Welch average: 15 segments") == 2
    assert png.stat().st_size > 1000


def test_orders_of_a_run_up_without_tacho_from_the_speed_range(tmp_path, capsys):
    # the pinion runs up 480 → 720 rpm in 6 s (linear: known speed), no speed or tacho channel: --speed-range
    # estimates the profile from the 1×GMF ridge; the start/end speeds within 0.05 % and the mesh line and its
    # sideband (0.8, 0.1) within 0.5 % in the order domain (references: the synthetic ones)
    t = np.arange(int(6 * FS)) / FS
    th = 8.0 * t + (1.0 / 3.0) * t ** 2                  # [rev]: 8 → 12 Hz
    x = 0.8 * np.cos(2 * np.pi * Z1 * th) + 0.1 * np.cos(2 * np.pi * (Z1 + 1) * th) \
        + np.random.default_rng(8).normal(0, 1e-3, t.size)
    p = write(tmp_path, {"acc": x})
    out = run_json(capsys, ["spectrum", str(p), "--teeth", str(Z1), "--orders", "--speed-range", "450,750"])
    o = out["orders"]
    assert o["speed_profile"].startswith("estimated from the order-25 line")
    assert o["speed_rpm_start"] == pytest.approx(480.0, rel=5e-4)
    assert o["speed_rpm_end"] == pytest.approx(720.0, rel=5e-4)
    lines = {r["label"]: r for r in o["lines"]}
    assert lines["1xGMF"]["amplitude"] == pytest.approx(0.8, rel=5e-3)
    assert lines["1xGMF+1xf1"]["amplitude"] == pytest.approx(0.1, rel=5e-3)
    assert o["tracked_order"] == 25 and o["tracked_line_snr_db"] > 30
    assert any("middle of --speed-range" in n for n in out["notices"])
    # the text output tells the speed profile and the order lines (a person reads the same table); --plot draws
    # the order spectrum beside the time spectrum
    png = tmp_path / "orders.png"
    assert main(["spectrum", str(p), "--teeth", str(Z1), "--orders", "--speed-range", "450,750", "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert png.stat().st_size > 1000
    start = next(ln for ln in text.splitlines() if ln.startswith("speed profile: "))
    assert float(start.split()[2]) == pytest.approx(480.0, rel=5e-4) and "rpm at the end" in start
    row = next(ln.split() for ln in text.splitlines() if ln.split()[:1] == ["1xGMF"] and "order" not in ln)
    assert float(row[1]) == pytest.approx(25.0) and float(row[2]) == pytest.approx(0.8, rel=5e-3)


def test_speed_range_options_are_checked(am_record, capsys):
    p, _, _ = am_record
    base = ["spectrum", str(p), "--channel", "acc", *GEAR]
    one_line_error(capsys, [*base, "--speed-range", "500,700"], "--speed-range", "give --orders too")
    one_line_error(capsys, [*base, "--orders", "--speed-range", "700,500"], "--speed-range = '700,500' is invalid")
    one_line_error(capsys, [*base, "--orders", "--track-order", "50"], "--track-order", "--speed-range")
    one_line_error(capsys, [*base, "--orders", "--speed-range", "500,700", "--track-order", "500"], "above Nyquist")


def test_orders_of_a_measured_record_follow_its_speed_drift(tmp_path, capsys):
    # a recording whose speed rises by 0.2 % through 4 s (23 teeth, nominal 2000 rpm, 25.6 kHz): resampled at its
    # constant running speed the mesh order smears (1×GMF reads 0.83 instead of 1); by default the profile is
    # followed within ±--speed-tolerance of the running speed and the orders read their amplitudes within 0.5 %;
    # --speed-exact keeps the constant nominal speed. References: the synthetic speed and amplitudes
    fs, z, f1 = 25600.0, 23, 2000.0 / 60.0
    t = np.arange(int(fs * 4.0)) / fs
    r = 1.0 + 5e-4 + 2e-3 * (t / t[-1] - 0.5)
    phase = 2 * np.pi * f1 * np.cumsum(r) / fs                 # pinion angle [rad]
    x = np.cos(z * phase) + 0.4 * np.cos(2 * z * phase) + 0.2 * np.cos(phase) \
        + np.random.default_rng(6).normal(0, 1e-3, t.size)
    p = tmp_path / "drift.npz"
    save_npz_atomic(p, {"time": t, "acc": x})
    base = ["spectrum", str(p), "--teeth", str(z), "--speed-rpm", "2000", "--fmax", "2000", "--orders"]
    o = run_json(capsys, base)["orders"]
    assert o["speed_profile"] == "estimated from the order-23 line within ±2 % of the running speed"
    assert o["speed_rpm_start"] == pytest.approx(2000 * r[0], rel=5e-4)
    assert o["speed_rpm_end"] == pytest.approx(2000 * r[-1], rel=5e-4)
    lines = {q["label"]: q for q in o["lines"]}
    for lab, a in (("1xGMF", 1.0), ("2xGMF", 0.4), ("1xf1", 0.2)):
        assert lines[lab]["amplitude"] == pytest.approx(a, rel=5e-3)
    o = run_json(capsys, [*base, "--speed-exact"])["orders"]
    assert o["speed_profile"] == "running speed (constant)"
    assert {q["label"]: q for q in o["lines"]}["1xGMF"]["amplitude"] < 0.9


def test_order_waterfall_takes_the_mesh_order_of_the_speed_channels_shaft():
    # GMF 250 Hz; the drive shaft at 10 Hz (order 25), the output at 7.8125 Hz (order 32): a results file names
    # the shaft of speed.<shaft>; a measured file's speed channel is the --teeth shaft's (f1)
    from gearbox_mbs.cli.spectrum import _gmf_order

    results = {"mesh_frequency_hz": 250.0, "shaft_frequencies_hz": {"f1": 10.0, "f2": 7.8125},
               "shaft_names": {"f1": "input", "f2": "output"}}
    assert _gmf_order(results, "speed.input") == 25.0 and _gmf_order(results, "speed.output") == 32.0
    assert _gmf_order(results, "speed.idler") is None
    assert _gmf_order({"mesh_frequency_hz": 250.0, "shaft_frequencies_hz": {"f1": 10.0}, "shaft_names": {}},
                      "tacho_speed") == 25.0
    assert _gmf_order({"mesh_frequency_hz": None, "shaft_frequencies_hz": {}, "shaft_names": {}}, "s") is None


def test_joint_speed_of_several_channels_is_their_inverse_variance_mean(tmp_path, capsys):
    # one gear pair at 599.7 rpm (0.05 % below the nominal 600), two sensors with their own noise (σ 0.01 and
    # 0.03, independent): each channel's estimate within 0.005 %, the joint one too, its σ below either channel's,
    # and it is the inverse-variance weighted mean of the two (identity); every table is fitted at that speed
    t = np.arange(int(4 * FS)) / FS
    f1 = F1 * 599.7 / 600.0
    line = np.cos(2 * np.pi * Z1 * f1 * t) + 0.2 * np.cos(2 * np.pi * (Z1 + 1) * f1 * t + 0.3) \
        + 0.3 * np.cos(2 * np.pi * 2 * Z1 * f1 * t + 1.0)
    rng = np.random.default_rng(4)
    p = write(tmp_path, {"a": line + rng.normal(0, 0.01, t.size), "b": 0.7 * line + rng.normal(0, 0.03, t.size)})
    gear = ["--teeth", str(Z1), "--speed-rpm", "600", "--fmax", "600"]              # the speed estimated
    out = run_json(capsys, ["spectrum", str(p), "--channel", "a,b", *gear])
    j = out["speed"]
    own = [(c["speed_rpm_channel"], c["speed_rpm_channel_std"]) for c in out["channels"]]
    w = np.array([1 / sd ** 2 for _, sd in own])
    assert j["speed_rpm"] == pytest.approx(np.sum(w * [v for v, _ in own]) / np.sum(w), rel=1e-12)
    assert j["speed_rpm_std"] < min(sd for _, sd in own)
    for v, _ in own + [(j["speed_rpm"], None)]:
        assert v == pytest.approx(599.7, rel=5e-5)
    assert j["chi2_per_dof"] < 9.0
    for c in out["channels"]:
        assert c["speed_rpm"] == j["speed_rpm"] and c["shaft_frequencies_hz"]["f1"] == pytest.approx(j["speed_rpm"] / 60)
        assert {r["label"]: r for r in c["lines"]}["1xGMF"]["frequency_hz"] == pytest.approx(Z1 * f1, rel=5e-5)
    # a channel of another speed (a second shaft on the same bench): said so, not hidden
    p2 = write(tmp_path, {"a": line, "c": np.cos(2 * np.pi * Z1 * F1 * 600.5 / 600.0 * t)}, name="two.npz")
    out = run_json(capsys, ["spectrum", str(p2), "--channel", "a,c", *gear])
    assert out["speed"]["chi2_per_dof"] > 9.0
    assert any("disagree beyond their uncertainties" in n for n in out["channels"][0]["notices"])
