"""Readers of measured signals: each format round-trips a file written by its own library; bad input → one
clear ValueError naming the file and the valid options."""

import numpy as np
import pytest

from gearbox_mbs.post.field_data import MeasuredSignal, read_signal
from gearbox_mbs.io import save_npz_atomic

FS = 2000.0
N = 400
T = np.arange(N) / FS
Y = 0.5 * np.sin(2 * np.pi * 250.0 * T) + 0.1 * np.cos(2 * np.pi * 7.8125 * T)
Y2 = -2.0 * Y + 0.3


def _write_csv(path, text):
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------------------------- CSV
def test_csv_time_and_value_with_units(tmp_path):
    p = tmp_path / "acc.csv"
    rows = "\n".join(f"{t + 0.5:.9f},{y:.12g},{z:.12g}" for t, y, z in zip(T, Y, Y2))
    _write_csv(p, "# exported by a DAQ\nTime [s],acc_x [m/s^2],acc_y (g)\n" + rows + "\n")
    s = read_signal(p, channel="acc_x")
    assert s.fs_hz == pytest.approx(FS, rel=1e-6)
    assert s.t0_s == pytest.approx(0.5)
    assert s.unit == "m/s^2"
    np.testing.assert_allclose(s.values, Y, atol=1e-11)
    s2 = read_signal(p, channel="ACC_Y (g)")           # the full header, case-insensitive
    assert s2.name == "acc_y" and s2.unit == "g"
    np.testing.assert_allclose(s2.values, Y2, atol=1e-11)
    assert read_signal(p, channel=1).name == "acc_y"   # index among the value columns


def test_csv_values_only_needs_a_sampling_rate(tmp_path):
    p = _write_csv(tmp_path / "v.txt", "\n".join(f"{y:.12g}" for y in Y))
    with pytest.raises(ValueError, match=r"v\.txt.*missing sampling rate.*--fs"):
        read_signal(p)
    s = read_signal(p, fs_hz=FS)
    assert s.fs_hz == FS and s.values.size == N
    assert s.time[-1] == pytest.approx((N - 1) / FS)


def test_csv_decimal_comma_and_byte_order_mark(tmp_path):
    p = tmp_path / "eu.csv"
    p.write_text("\ufeffZeit [s];Beschl. [m/s^2]\n" + "\n".join(f"{t:.9f};{y:.12g}".replace(".", ",")
                                                           for t, y in zip(T, Y)), encoding="utf-8")
    s = read_signal(p)
    assert s.fs_hz == pytest.approx(FS, rel=1e-6) and s.unit == "m/s^2" and s.name == "Beschl."
    np.testing.assert_allclose(s.values, Y, atol=1e-11)


def test_csv_semicolon_and_whitespace(tmp_path):
    p = _write_csv(tmp_path / "a.csv", "t;a\n" + "\n".join(f"{t:.9f};{y:.12g}" for t, y in zip(T, Y)))
    np.testing.assert_allclose(read_signal(p).values, Y, atol=1e-11)
    p = _write_csv(tmp_path / "b.txt", "\n".join(f"{t:.9f}   {y:.12g}" for t, y in zip(T, Y)))
    with pytest.raises(ValueError, match=r"2 columns.*'col0', 'col1'"):
        read_signal(p)                                 # no header: columns col0, col1, none is time
    assert read_signal(p, channel="col1", fs_hz=FS).values.size == N


@pytest.mark.parametrize("text, msg", [
    ("", r"empty"),
    ("# only a comment\n", r"empty \(no data rows\)"),
    ("time,acc\n", r"header but no data rows"),
    ("time,acc\n0,1\n0.001,x\n", r"data row 2 is not 2 numbers"),
    ("time,acc\n0,1\n0.001,2\n0.0035,3\n", r"not uniformly sampled"),
    ("time,acc\n0,1\n0,2\n", r"not increasing"),
    ("time,a,b\n0,1,2\n0.001,1,2\n", r"has 2 columns; choose one.*'a', 'b'"),
])
def test_csv_bad_input(tmp_path, text, msg):
    p = _write_csv(tmp_path / "bad.csv", text)
    with pytest.raises(ValueError, match=msg) as err:
        read_signal(p)
    assert "bad.csv" in str(err.value) and "\n" not in str(err.value)


def test_unknown_column_lists_the_valid_ones(tmp_path):
    p = _write_csv(tmp_path / "a.csv", "time,acc\n0,1\n0.001,2\n")
    with pytest.raises(ValueError, match=r"a\.csv: unknown column 'force'; valid: 'acc'"):
        read_signal(p, channel="force")


def test_contradicting_sampling_rate(tmp_path):
    p = _write_csv(tmp_path / "a.csv", "time,acc\n0,1\n0.001,2\n0.002,2\n")
    with pytest.raises(ValueError, match=r"contradicts the file's sampling \(1000 Hz\)"):
        read_signal(p, fs_hz=2000.0)
    assert read_signal(p, fs_hz=1000.0).fs_hz == 1000.0


def test_generic_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_signal(tmp_path / "missing.csv")
    with pytest.raises(ValueError, match=r"unsupported file type '\.xyz'.*\.csv.*\.tdms"):
        read_signal(tmp_path / "a.xyz")
    (tmp_path / "zero.wav").write_bytes(b"")
    with pytest.raises(ValueError, match=r"zero\.wav: is empty"):
        read_signal(tmp_path / "zero.wav")


# ------------------------------------------------------------------------------------------------- WAV
def test_wav_float_and_int16_round_trip(tmp_path):
    import scipy.io.wavfile
    p = tmp_path / "f.wav"
    scipy.io.wavfile.write(p, int(FS), Y.astype(np.float32))
    s = read_signal(p)
    assert s.fs_hz == FS and s.name == "ch0"
    np.testing.assert_allclose(s.values, Y, atol=1e-7)        # float32 round-off
    p = tmp_path / "i.wav"
    stereo = np.c_[np.round(Y * 32767), np.round(Y2 / 4 * 32767)].astype(np.int16)
    scipy.io.wavfile.write(p, int(FS), stereo)
    s = read_signal(p, channel="ch1")
    assert s.unit == "FS"
    np.testing.assert_allclose(s.values, stereo[:, 1] / 32768.0, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"has 2 channels; choose one.*'ch0', 'ch1'"):
        read_signal(p)
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"RIFF0000WAVEjunkjunkjunk")
    with pytest.raises(ValueError, match=r"bad\.wav: is not a readable WAV file"):
        read_signal(bad)


# ------------------------------------------------------------------------------------------------- MAT
def test_mat_time_vector_fs_scalar_and_matrix(tmp_path):
    import scipy.io
    p = tmp_path / "m.mat"
    scipy.io.savemat(p, {"t": T + 1.0, "acc": Y})
    s = read_signal(p)
    assert s.name == "acc" and s.fs_hz == pytest.approx(FS) and s.t0_s == pytest.approx(1.0)
    np.testing.assert_array_equal(s.values, Y)
    p = tmp_path / "fs.mat"
    scipy.io.savemat(p, {"Fs": FS, "data": np.c_[Y, Y2]})
    s = read_signal(p, channel="data[1]")
    assert s.fs_hz == FS
    np.testing.assert_array_equal(s.values, Y2)
    p = tmp_path / "nofs.mat"
    scipy.io.savemat(p, {"acc": Y})
    with pytest.raises(ValueError, match=r"nofs\.mat: missing sampling rate"):
        read_signal(p)
    assert read_signal(p, fs_hz=FS).values.size == N
    with pytest.raises(ValueError, match=r"unknown variable 'force'; valid: 'acc'"):
        read_signal(p, channel="force", fs_hz=FS)
    bad = tmp_path / "bad.mat"
    bad.write_bytes(b"\x00" * 64 + b"not matlab")
    with pytest.raises(ValueError, match=r"bad\.mat: is not a readable MATLAB"):
        read_signal(bad)


# ------------------------------------------------------------------------------------------------- UFF
def test_uff_dataset58_round_trip(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    p = tmp_path / "m.uff"
    u = pyuff.UFF(str(p))
    sets = []
    for name, y in (("seat x", Y), ("seat y", Y2)):
        sets.append(pyuff.prepare_58(
            func_type=1, id1=name, rsp_node=1, rsp_dir=1 if name.endswith("x") else 2, ref_node=1, ref_dir=1,
            data=y, x=T, abscissa_spacing=1, abscissa_min=0.0, abscissa_inc=1 / FS, ord_data_type=4,
            abscissa_spec_data_type=17, ordinate_spec_data_type=12, orddenom_spec_data_type=0,
            z_axis_spec_data_type=0, ordinate_axis_units_lab="m/s^2"))
    u.write_sets(sets, mode="overwrite")
    s = read_signal(p, channel="seat y")
    assert s.fs_hz == pytest.approx(FS) and s.unit == "m/s^2"
    np.testing.assert_allclose(s.values, Y2, rtol=1e-10, atol=1e-12)   # ASCII UFF keeps 12 digits
    with pytest.raises(ValueError, match=r"has 2 data sets; choose one.*'seat x', 'seat y'"):
        read_signal(p)
    bad = tmp_path / "bad.uff"
    bad.write_text("    -1\n   151\nnot a real set\n")
    with pytest.raises(ValueError, match=r"bad\.uff"):
        read_signal(bad)


# ------------------------------------------------------------------------------------------------ TDMS
def test_tdms_round_trip(tmp_path):
    nptdms = pytest.importorskip("nptdms")
    p = tmp_path / "m.tdms"
    with nptdms.TdmsWriter(str(p)) as w:
        w.write_segment([
            nptdms.ChannelObject("gearbox", "acc", Y, properties={"wf_increment": 1 / FS, "unit_string": "m/s^2"}),
            nptdms.ChannelObject("gearbox", "speed", Y2, properties={"wf_increment": 1 / FS}),
            nptdms.ChannelObject("raw", "nofs", Y),
        ])
    s = read_signal(p, channel="acc")                 # short name, unique
    assert s.name == "gearbox/acc" and s.unit == "m/s^2" and s.fs_hz == pytest.approx(FS)
    np.testing.assert_array_equal(s.values, Y)
    np.testing.assert_array_equal(read_signal(p, channel="gearbox/speed").values, Y2)
    with pytest.raises(ValueError, match=r"m\.tdms: missing sampling rate"):
        read_signal(p, channel="raw/nofs")
    with pytest.raises(ValueError, match=r"unknown channel 'x'; valid: 'gearbox/acc', 'gearbox/speed', 'raw/nofs'"):
        read_signal(p, channel="x")
    bad = tmp_path / "bad.tdms"
    bad.write_bytes(b"TDSm" + b"\x00" * 8)
    with pytest.raises(ValueError, match=r"bad\.tdms"):
        read_signal(bad)


# --------------------------------------------------------------------------------------- results (.npz)
def test_results_npz_default_channel_and_units(tmp_path):
    p = tmp_path / "r.npz"
    save_npz_atomic(p, {"time": T, "mesh_force.pinion-gear.L": Y * 1e4, "housing_acc.seat-input-fixed.y": Y2,
                        "housing_acc.seat-input-fixed.x": Y}, {"seed": 1})
    s = read_signal(p)
    assert s.name == "housing_acc.seat-input-fixed.x" and s.unit == "m/s^2"
    s = read_signal(p, channel="mesh_force.pinion-gear.L")
    assert s.unit == "N" and s.fs_hz == pytest.approx(FS)
    np.testing.assert_array_equal(s.values, Y * 1e4)
    with pytest.raises(ValueError, match=r"r\.npz: unknown channel 'dte'; valid: .*'housing_acc"):
        read_signal(p, channel="dte")
    bad = tmp_path / "bad.npz"
    bad.write_text("garbage")
    with pytest.raises(ValueError, match=r"bad\.npz: is not an \.npz file"):
        read_signal(bad)
    with pytest.raises(ValueError, match="is a directory"):
        read_signal(tmp_path)
    q = tmp_path / "notime.npz"
    save_npz_atomic(q, {"acc": Y})
    with pytest.raises(ValueError, match=r"notime\.npz: has no 'time' array"):
        read_signal(q)


def test_measured_signal_validation():
    with pytest.raises(ValueError, match=r"fs_hz = -1.0 is invalid"):
        MeasuredSignal("a", Y, -1.0)
    with pytest.raises(ValueError, match=r"NaN or inf"):
        MeasuredSignal("a", np.r_[Y, np.nan], FS)
    s = MeasuredSignal("a", Y, FS, "m/s^2")
    assert not s.values.flags.writeable
    assert s.duration_s == pytest.approx(N / FS)
    assert s.scaled(9.80665, "m/s^2").values[5] == pytest.approx(9.80665 * Y[5])


# ---------------------------------------------------------------- what the file says: rate, unit, names
def test_mat_struct_with_rate_unit_and_name_fields(tmp_path):
    import scipy.io
    p = tmp_path / "rig.mat"
    # a DAQ-style export: one struct per channel with its own rate, unit and name; a matrix with names/units
    scipy.io.savemat(p, {"acc": {"data": Y, "fs": FS, "unit": "m/s^2", "name": "pinion bearing"},
                         "force": {"y": Y2, "dt": 1 / (2 * FS), "units": "kN"},
                         "block": np.c_[Y, Y2], "names": np.array(["tacho", "mic"], dtype=object),
                         "units": np.array(["V", "Pa"], dtype=object), "Fs": 3 * FS})
    s = read_signal(p, channel="acc")                       # the struct's name: it holds one signal
    assert s.name == "acc.data" and s.fs_hz == FS and s.unit == "m/s^2" and s.quantity == "acceleration"
    np.testing.assert_array_equal(s.values, Y)
    assert read_signal(p, channel="pinion bearing").name == "acc.data"   # its name field
    f = read_signal(p, channel="force.y")
    assert f.fs_hz == pytest.approx(2 * FS) and f.unit == "kN"           # from the step dt
    m = read_signal(p, channel="mic")
    assert m.name == "block[1]" and m.unit == "Pa" and m.fs_hz == 3 * FS
    np.testing.assert_array_equal(m.values, Y2)


def _two_mat_streams(path, first, second):
    """One .mat file holding the variable 'acc' twice, as some writers produce: the data elements of two
    files written by scipy.io.savemat one after the other behind the first file's 128-byte header."""
    import scipy.io
    a, b = path.with_suffix(".a.mat"), path.with_suffix(".b.mat")
    scipy.io.savemat(a, {"acc": first, "fs": FS})
    scipy.io.savemat(b, {"acc": second})
    path.write_bytes(a.read_bytes() + b.read_bytes()[128:])
    return path


def test_mat_repeated_name_resolved_by_content_with_a_notice_and_no_warning(tmp_path):
    import warnings
    p = _two_mat_streams(tmp_path / "dup.mat", np.zeros(N), Y)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                       # nothing may leak out as a Python warning
        s = read_signal(p)
    np.testing.assert_array_equal(s.values, Y)               # the copy that holds a signal, not the zeros
    assert any("'acc' appears 2×" in n and "all zeros" in n for n in s.notices)
    q = _two_mat_streams(tmp_path / "dup2.mat", Y2, Y)
    with pytest.raises(ValueError, match=r"has 2 variables; choose one.*'acc', 'acc#2'"):
        read_signal(q)
    assert read_signal(q, channel="acc#2").values[3] == Y[3]
    assert any("different signals" in n for n in read_signal(q, channel="acc").notices)


def test_wav_library_warning_becomes_a_notice(tmp_path):
    import struct
    import warnings

    import scipy.io.wavfile
    p = tmp_path / "w.wav"
    scipy.io.wavfile.write(p, int(FS), Y.astype(np.float32))
    raw = p.read_bytes()
    extra = b"junk" + struct.pack("<I", 4) + b"abcd"          # a chunk scipy does not know
    raw = raw[:4] + struct.pack("<I", len(raw) - 8 + len(extra)) + raw[8:] + extra
    p.write_bytes(raw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = read_signal(p)
    assert s.fs_hz == FS and len(s.notices) == 1 and s.notices[0].startswith("scipy.io.wavfile: ")
    assert "\n" not in s.notices[0]


def test_uff_quantity_from_the_data_type_and_several_channels_at_once(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    from gearbox_mbs.post.field_data import read_signals
    p = tmp_path / "q.uff"
    u = pyuff.UFF(str(p))
    u.write_sets([pyuff.prepare_58(
        func_type=1, id1=name, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=1, data=y, x=T, abscissa_spacing=1,
        abscissa_min=0.0, abscissa_inc=1 / FS, ord_data_type=4, abscissa_spec_data_type=17,
        ordinate_spec_data_type=dtype, orddenom_spec_data_type=0, z_axis_spec_data_type=0)
        for name, y, dtype in (("seat z", Y, 12), ("load", Y2, 13))], mode="overwrite")
    acc, load = read_signals(p)
    assert (acc.name, acc.quantity, load.name, load.quantity) == ("seat z", "acceleration", "load", "force")
    np.testing.assert_allclose(load.values, Y2, rtol=1e-10, atol=1e-12)


def test_tdms_same_channel_name_in_two_groups(tmp_path):
    nptdms = pytest.importorskip("nptdms")
    from gearbox_mbs.post.field_data import channel_names
    p = tmp_path / "g.tdms"
    with nptdms.TdmsWriter(str(p)) as w:
        w.write_segment([
            nptdms.ChannelObject("input", "acc", Y, properties={"wf_increment": 1 / FS, "unit_string": "g"}),
            nptdms.ChannelObject("output", "acc", Y2, properties={"wf_increment": 1 / FS, "unit_string": "g"})])
    assert channel_names(p) == ["input/acc", "output/acc"]
    with pytest.raises(ValueError, match=r"unknown channel 'acc'; valid: 'input/acc', 'output/acc'"):
        read_signal(p, channel="acc")                       # ambiguous short name: no silent choice
    s = read_signal(p, channel="output/acc")
    assert s.unit == "g" and s.quantity == "acceleration"


def test_units_and_quantities():
    from gearbox_mbs.post.field_data import to_si, unit_quantity
    assert unit_quantity("mm/s²") == ("acceleration", 1e-3, "m/s^2")
    assert unit_quantity("m/s2")[0] == "acceleration" and unit_quantity("g")[1] == 9.80665
    assert unit_quantity("N")[0] == "force" and unit_quantity("kN")[1] == 1e3
    assert unit_quantity("Nm")[0] == "torque" and unit_quantity("nm") is None   # a nanometre, not a torque
    assert unit_quantity("N·m")[0] == "torque" and unit_quantity("") is None and unit_quantity("furlong") is None
    s = to_si(MeasuredSignal("a", Y, FS, "mm/s^2"))
    assert s.unit == "m/s^2" and s.values[7] == pytest.approx(1e-3 * Y[7]) and "converted" in s.notices[0]
