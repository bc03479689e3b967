"""Order-tracked waterfall (gearbox_mbs.post.order_tracking) on synthetic run-ups with analytic order content.

Reference (independent of the code under test): a shaft whose speed ramps linearly, f(t) = f0 + a t [Hz], has
the angle θ(t) = f0 t + a t²/2 [rev] in closed form; x(t) = Σ A_o cos(2π o θ(t) + φ_o) holds lines of the
orders o with amplitudes A_o (constant, or a known function of the speed) — chirps in time, single lines in
angle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.post.order_tracking import gmf_order, order_cuts_figure, order_waterfall, order_waterfall_arrays, \
    waterfall_figure
from gearbox_mbs.post.results import Results

FS = 20000.0              # sampling rate [Hz]
T = 4.0                   # run-up time [s]
F0, F1 = 100 / 60, 900 / 60   # shaft speed 100 → 900 rpm [Hz]
A_GMF = 1500.0            # order-25 (mesh) amplitude [N]


def _a3(f_hz):
    """Amplitude of order 3 [N], linear in the shaft speed f [Hz]."""
    return 20.0 + 4.0 * f_hz


def _runup():
    t = np.arange(int(T * FS) + 1) / FS
    a = (F1 - F0) / T
    f = F0 + a * t
    theta = F0 * t + 0.5 * a * t * t
    x = 3e4 + A_GMF * np.cos(2 * np.pi * 25 * theta + 0.4) + _a3(f) * np.cos(2 * np.pi * 3 * theta - 1.1)
    return t, x, 2 * np.pi * f, a


def test_order_amplitudes_and_positions_of_a_linear_runup():
    t, x, om, a = _runup()
    wf = order_waterfall_arrays(t, x, om, revs_per_slice=2.0, overlap=0.5)
    assert wf.d_order == pytest.approx(0.5, rel=1e-12)
    assert wf.speed_rpm.size > 20
    # the lines stay on their order bins: the largest bin near 25 and near 3 is exactly that order
    for o in (25.0, 3.0):
        near = np.abs(wf.order - o) <= 2.0
        k = np.flatnonzero(near)[np.argmax(wf.amplitude[:, near], axis=1)]
        assert np.all(wf.order[k] == o)
    # amplitudes within 1 % (mesh order constant, order 3 linear in the speed of the slice)
    a25 = wf.order_cut(25.0)
    assert np.max(np.abs(a25 / A_GMF - 1)) < 0.01
    a3 = wf.order_cut(3.0)
    assert np.max(np.abs(a3 / _a3(wf.speed_rpm / 60) - 1)) < 0.01
    # slice speeds: the Hann-weighted mean over the slice's two revolutions of the analytic f(θ) = √(f0² + 2aθ)
    # (quadrature of the closed form), the slice placed by its centre time
    theta_c = F0 * wf.time_s + 0.5 * a * wf.time_s ** 2
    ref = []
    for tc in theta_c:
        def weighted(th, tc=tc):
            return math.sin(math.pi * (th - tc + 1.0) / 2.0) ** 2 * math.sqrt(F0 ** 2 + 2 * a * th)
        ref.append(60 * scipy.integrate.quad(weighted, tc - 1.0, tc + 1.0)[0] / 1.0)
    assert np.max(np.abs(wf.speed_rpm / np.array(ref) - 1)) < 1e-4
    assert np.all(np.diff(wf.speed_rpm) > 0)


def test_fractional_order_is_refined_between_bins():
    """An order off the bins (1.3 with 2-rev slices: 0.6 bins) reads its amplitude after refinement."""
    t = np.arange(int(3.0 * FS) + 1) / FS
    a = (F1 - F0) / 3.0
    theta = F0 * t + 0.5 * a * t * t
    x = 7.0 * np.cos(2 * np.pi * 1.3 * theta)
    wf = order_waterfall_arrays(t, x, 2 * np.pi * (F0 + a * t), revs_per_slice=2.0)
    assert np.max(np.abs(wf.order_cut(1.3) / 7.0 - 1)) < 0.01


def _results(rpm=900.0):
    t, x, om, _ = _runup()
    meta = dict(mesh_frequency_hz=25 * rpm / 60, scenario=dict(speed_rpm=rpm),
                shaft_speed_ratios={"input": 1.0, "output": -25 / 32})
    return Results(time=t, channels={"mesh_force.p-g.L": x, "speed.input": om, "speed.output": -om * 25 / 32},
                   metadata=meta)


def test_results_interface_finds_the_drive_shaft_and_its_mesh_order():
    res = _results()
    assert gmf_order(res.metadata, "input") == pytest.approx(25.0, rel=1e-12)
    assert gmf_order(res.metadata, "output") == pytest.approx(32.0, rel=1e-12)     # teeth of the gear
    wf = order_waterfall(res, "mesh_force.p-g.L", revs_per_slice=2.0, t_start_s=0.5)
    assert wf.shaft == "input" and wf.unit == "N" and wf.gmf_order == pytest.approx(25.0)
    assert wf.time_s.min() > 0.5
    cut = wf.order_cut_at(25.0, [300.0, 600.0])
    assert np.max(np.abs(cut / A_GMF - 1)) < 0.01
    d = wf.as_dict()
    assert set(d["order_cuts"]) == {"1xGMF", "2xGMF", "3xGMF", "4xGMF"}
    # on the output shaft (speed 25/32 of the input, other sense) the mesh line is order 32
    wo = order_waterfall(res, "mesh_force.p-g.L", shaft="output", revs_per_slice=2.0)
    assert np.max(np.abs(wo.order_cut(32.0) / A_GMF - 1)) < 0.01


def test_figures_mark_the_gmf_orders():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wf = order_waterfall(_results(), "mesh_force.p-g.L", revs_per_slice=2.0, overlap=0.5)
    fig = waterfall_figure(wf)
    texts = [tx.get_text().strip() for tx in fig.axes[0].texts]
    assert texts == ["1xGMF", "2xGMF", "3xGMF", "4xGMF"]
    plt.close(fig)
    fig = order_cuts_figure(wf, reference={"1xGMF": ([100.0, 900.0], [A_GMF, A_GMF])})
    assert len(fig.axes[0].lines) == 5
    plt.close(fig)


def test_bad_input_names_the_option():
    res = _results()
    with pytest.raises(ParameterError, match="channel"):
        order_waterfall(res, "mesh_force.nope.L")
    with pytest.raises(ParameterError, match="shaft"):
        order_waterfall(res, "mesh_force.p-g.L", shaft="middle")
    with pytest.raises(ParameterError, match="revs_per_slice"):
        order_waterfall(res, "mesh_force.p-g.L", revs_per_slice=1e4)
    with pytest.raises(ParameterError, match="window"):
        order_waterfall(res, "mesh_force.p-g.L", window="no-such-window")
    t, x, om, _ = _runup()
    om = om.copy()
    om[100:200] = 0.0
    with pytest.raises(ParameterError, match="speed_hz"):
        order_waterfall_arrays(t, x, om)
