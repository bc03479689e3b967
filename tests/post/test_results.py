"""Results conveniences (``spectrum``, ``plot``, ``unit``) on a synthetic record whose lines are known exactly.

Reference (independent of the code under test): the record is written here as a sum of sines of chosen
amplitudes at the mesh frequency and a shaft sideband, so the spectrum must read those amplitudes back.
"""

import matplotlib
import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.post.results import Results

GMF = 250.0                 # 25 teeth at 600 r/min [Hz]
F2 = 600 / 60 * 25 / 32     # output shaft [Hz]
A_GMF, A_SB, MEAN = 3.0e3, 0.4e3, 8.0e5   # [N]


def _results() -> Results:
    fs, t_end = 10_000.0, 1.2
    t = np.arange(int(round(t_end * fs)) + 1) / fs
    x = MEAN + A_GMF * np.sin(2 * np.pi * GMF * t) + A_SB * np.sin(2 * np.pi * (GMF + F2) * t + 0.3)
    meta = {"mesh_frequency_hz": GMF, "steady_start": 0.2,
            "scenario": {"speed_rpm": 600.0}, "shaft_speed_ratios": {"input": 1.0, "output": -25 / 32}}
    return Results(time=t, channels={"mesh_force.pinion-gear.L": x, "dte.pinion-gear.L": 1e-6 * np.cos(t)},
                   metadata=meta)


def test_spectrum_reads_back_the_written_lines_with_their_gear_labels():
    s = _results().spectrum("mesh_force.pinion-gear.L")
    assert s["unit"] == "N" and s["t_start_s"] == pytest.approx(0.2) and s["mesh_frequency_hz"] == GMF
    by_label = {p["label"]: p for p in s["peaks"]}
    # one tone refined between bins is exact for the window; the other line lies 8 bins away (Δf = 1 Hz), where
    # the Hann leakage is < 1e-4 of it: 1 N of 3 kN (and of 0.4 kN) covers that
    assert by_label["1xGMF"]["frequency_hz"] == pytest.approx(GMF, abs=1e-3)
    assert by_label["1xGMF"]["amplitude"] == pytest.approx(A_GMF, abs=1.0)
    sideband = [p for p in s["peaks"] if abs(p["frequency_hz"] - (GMF + F2)) < 0.1]
    assert sideband and sideband[0]["amplitude"] == pytest.approx(A_SB, abs=1.0)
    assert sideband[0]["label"] == "1xGMF+1xf2"
    assert len(s["frequency_hz"]) == len(s["amplitude"]) and s["df_hz"] == pytest.approx(1.0, rel=1e-3)


def test_spectrum_window_start_can_be_given():
    s = _results().spectrum("mesh_force.pinion-gear.L", t_start=0.7)
    assert s["t_start_s"] == 0.7 and s["df_hz"] == pytest.approx(2.0, rel=1e-3)   # 0.5 s analysed


def test_plot_draws_the_channel_data_and_the_spectrum():
    matplotlib.use("Agg")
    res = _results()
    fig = res.plot("mesh_force.pinion-gear.L", t_start=0.5)
    (line,) = fig.axes[0].get_lines()
    keep = res.time >= 0.5 - 1e-12
    np.testing.assert_array_equal(line.get_ydata(), res["mesh_force.pinion-gear.L"][keep])
    assert fig.axes[0].get_ylabel() == "[N]"
    fig = res.plot(["mesh_force.pinion-gear.L"], kind="spectrum")
    assert "amplitude" in fig.axes[0].get_ylabel()


def test_plot_and_spectrum_reject_unknown_channels_and_kinds():
    res = _results()
    with pytest.raises(KeyError, match="available"):
        res.plot("mesh_force.nope.L")
    with pytest.raises(KeyError, match="available"):
        res.spectrum("mesh_force.nope.L")
    with pytest.raises(ParameterError, match="kind"):
        res.plot("dte.pinion-gear.L", kind="bode")
    assert res.unit("dte.pinion-gear.L") == "m" and res.unit("whatever") == ""
