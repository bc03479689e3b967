"""The bundled run-up scenario (gearbox_mbs.catalog.scenarios.runup): its speed reference against the closed
form of a hold followed by a linear ramp (independent), and — slow — a time-integrated run-up at the test size
whose speed follows that reference and whose order-tracked mesh line is read by the waterfall."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from gearbox_mbs.catalog import load_scenario, scenario_names
from gearbox_mbs.catalog.scenarios import runup
from gearbox_mbs.errors import ParameterError

RPM = 2 * math.pi / 60


def test_runup_is_bundled_and_its_speed_reference_is_a_hold_then_a_linear_ramp():
    assert "runup" in scenario_names() and load_scenario("runup") is runup
    sc = runup.scenario("coarse")
    hold, T = sc.speed_hold_s, sc.speed_ramp_s
    om0, om1 = 100 * RPM, 900 * RPM
    for t in (0.0, 0.5 * hold, hold, hold + 0.25 * T, hold + 0.5 * T, hold + T, sc.t_end):
        expected = om0 + (om1 - om0) * min(max(t - hold, 0.0) / T, 1.0)
        assert sc.drive_reference(t)[1] == pytest.approx(expected, rel=1e-12)
    # the angle is the integral of the speed (quadrature of the closed form above)
    for t in (0.2, 1.7, sc.t_end):
        th = scipy.integrate.quad(lambda s: om0 + (om1 - om0) * min(max(s - hold, 0.0) / T, 1.0), 0, t,
                                  points=[hold, hold + T], limit=200)[0]
        assert sc.drive_reference(t)[0] == pytest.approx(th, rel=1e-10)
    # the load reaches its torque before the speed moves, then stays constant
    assert sc.load_torque(hold) == pytest.approx(sc.torque) and sc.load_torque(sc.t_end) == sc.torque
    # the run-up ends at its scenario speed; without a ramp it is that constant speed (frequency domain)
    assert sc.omega == pytest.approx(om1)
    flat = sc.with_(speed_ramp_s=0.0)
    assert flat.drive_reference(0.3) == pytest.approx((0.3 * om1, om1))
    d = sc.describe()
    assert d["speed_start_rpm"] == 100.0 and d["speed_ramp_shape"] == "linear"
    assert runup.scenario("test").t_end < 0.5
    with pytest.raises(ParameterError, match="speed_start_rpm"):
        sc.with_(speed_start_rpm=1000.0)
    with pytest.raises(ValueError, match="level"):
        runup.scenario("huge")


@pytest.mark.slow
def test_runup_at_test_size_follows_its_reference_and_is_order_tracked(tmp_path):
    """Linear formulation, rigid housing, test size (≈ 4500 steps). The drive speed follows the ramp (a PD
    speed drive: within 2 % once the load is on); in 1-revolution slices (order bins 1 apart) the largest bin
    within ±5 orders of the mesh line is order 25 = the pinion's teeth in every slice, at a sweep rate of
    3200 rpm/s."""
    from gearbox_mbs.simulation import Simulation

    res = Simulation(runup.gearbox("test"), runup.scenario("test"), formulation="linear", quiet=True).run()
    assert res.ok
    sc = runup.scenario("test")
    ref = np.array([sc.drive_reference(t)[1] for t in res.time])
    m = res.time > sc.speed_hold_s + 0.05
    assert np.max(np.abs(res["speed.input"][m] / ref[m] - 1)) < 0.02
    wf = runup.runup_waterfall(res, revs_per_slice=1.0)
    assert wf.speed_rpm.size >= 4
    assert wf.gmf_order == pytest.approx(25.0)
    near = np.abs(wf.order - 25.0) <= 5.0
    k = np.flatnonzero(near)[np.argmax(wf.amplitude[:, near], axis=1)]
    assert np.all(wf.order[k] == 25.0)
    png = runup.waterfall_png(res, tmp_path / "runup.png")
    assert (tmp_path / "runup.png").stat().st_size > 1000 and png.endswith("runup.png")


@pytest.mark.slow
def test_runup_gmf_order_cut_matches_the_harmonic_sweep_at_600_rpm():
    """A short run-up 550 → 650 rpm at the full scenario's sweep rate (200 rpm/s) after a 0.5 s hold (the load
    transient decays), coarse model, rigid housing, linear formulation, 80 steps per mesh period, trapezoidal rule: the 1× and 2×GMF order cuts of the mesh force at the slice nearest 600 rpm within 5 %
    of the harmonic sweep (an independent method: periodic linearisation about the loaded static path, no time
    integration). Measured: +0.7 / +1.6 % at 601 rpm (the whole run-up, validation/runup.md: +0.6 / +0.8 % at
    602 rpm); no slice loses contact there and no mode crosses 1× or 2×GMF within ±40 rpm of 600 rpm."""
    from gearbox_mbs.frequency.harmonic import harmonic_sweep
    from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
    from gearbox_mbs.simulation import Simulation

    full = runup.scenario("coarse")
    sc = full.with_(name="runup-600", speed_start_rpm=550.0, speed_rpm=650.0, speed_hold_s=0.5, speed_ramp_s=0.5,
                    t_end=1.0, solver=full.solver.with_(steps_per_mesh=80, spectral_radius=1.0))
    gb = runup.gearbox("coarse")
    res = Simulation(gb, sc, formulation="linear", quiet=True).run()
    assert res.ok
    wf = runup.runup_waterfall(res, revs_per_slice=1.0)
    i = int(np.argmin(np.abs(wf.speed_rpm - 600.0)))
    assert abs(wf.speed_rpm[i] - 600.0) < 10.0
    st = loaded_state(linear_model(gb, sc.with_(speed_ramp_s=0.0)))
    sw = harmonic_sweep(st, [wf.speed_rpm[i]])
    assert not sw.contact_lost[0]
    for h in (1, 2):
        ours = wf.order_cut(h * wf.gmf_order)[i]
        theirs = sw.amplitude(runup.CHANNEL, f"{h}xGMF")[0]
        assert ours == pytest.approx(theirs, rel=0.05), (h, ours, theirs)
