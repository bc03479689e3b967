"""Scenario scripts of the seed 002/003 error study (gearbox_mbs/catalog/scenarios/) on the Exudyn model, read with
gearbox_mbs.post.signal: operating points, the eccentricity line, the crowning reduction under tilt."""

import importlib

import numpy as np

import pytest

from gearbox_mbs.post import signal as sig

SCRIPTS = ("tilt_0p03deg", "eccentricity_0p2mm", "crowning_tilt", "crowning_eccentricity", "field_226hz",
           "field_177hz", "tilt_sweep")


def _mod(name):
    return importlib.import_module(f"gearbox_mbs.catalog.scenarios.{name}")


@pytest.mark.parametrize("name, gmf_hz", [("field_226hz", 226.2), ("field_177hz", 177.13), ("tilt_0p03deg", 250.0)])
def test_operating_point_gives_the_seed_mesh_frequency(name, gmf_hz):
    # the builder computes f_m = z1·n1/60 from the gearbox and the scenario's speed on its own: it must land on
    # the seed's mesh frequencies (226.2 / 177.13 Hz measured, 250 Hz simulated) to round-off
    pytest.importorskip("exudyn")
    from gearbox_mbs.simulation import Simulation
    m = _mod(name)
    model = Simulation(m.gearbox("test"), m.scenario("test"), quiet=True).build()
    assert model.mesh_frequency == pytest.approx(gmf_hz, rel=1e-12)


@pytest.mark.parametrize("name", SCRIPTS)
def test_scripts_import_without_running(name):
    # importable (the sweep adapter and `gearbox-mbs run` load them); computing happens only on call
    m = _mod(name)
    assert callable(m.scenario) and callable(m.gearbox)
    assert m.scenario("test").t_end <= 0.1      # the test level stays small


def _run(name, t_end, steady):
    pytest.importorskip("exudyn")
    from gearbox_mbs.simulation import Simulation
    m = _mod(name)
    res = Simulation(m.gearbox("test"), m.scenario("test").with_(t_end=t_end, steady_start=steady), quiet=True).run()
    assert res.ok, res.metadata.get("message")
    fs = 1.0 / (res.time[1] - res.time[0])
    return res, fs


@pytest.mark.slow
def test_eccentricity_puts_a_line_at_the_eccentric_shaft_frequency():
    # the eccentric half (output gear, 7.8125 Hz at 600 rpm) modulates its gap once per revolution: a line at
    # the output shaft frequency appears in the mesh force that perfect gears do not have. 0.32 s of steady
    # state resolves it (Δf = 3.1 Hz, the line 2.5 bins from DC)
    f_out = 600.0 / 60.0 * 25 / 32
    amps = {}
    for name in ("baseline", "eccentricity_0p2mm"):
        res, fs = _run(name, 0.42, 0.1)
        x = sig.steady_window(res["mesh_force.pinion-gear.L"], fs, 0.1, t0_s=res.time[0])
        spec = sig.amplitude_spectrum(x, fs)
        line = spec.amplitude_at(f_out, search_bins=1)
        amps[name] = line.amplitude
        if name != "baseline":
            assert line.frequency_hz == pytest.approx(f_out, abs=0.5 * spec.df_hz)   # a line, at f_out
    assert amps["eccentricity_0p2mm"] > 10 * amps["baseline"]


@pytest.mark.slow
def test_crowning_lowers_the_mesh_force_at_the_mesh_frequency_under_tilt():
    # seed 002 Table 2: 7019 → 5411 N. Crowning relieves the face ends where the tilt concentrates the load,
    # so the mesh-stiffness fluctuation — and the GMF line — shrinks on both halves
    gmf = 250.0
    amp = {}
    for name in ("tilt_0p03deg", "crowning_tilt"):
        res, fs = _run(name, 0.2, 0.1)
        for h in "LR":
            x = sig.steady_window(res[f"mesh_force.pinion-gear.{h}"], fs, 0.1, t0_s=res.time[0])
            amp[name, h] = sig.amplitude_spectrum(x, fs).amplitude_at(gmf).amplitude
    for h in "LR":
        assert amp["crowning_tilt", h] < 0.97 * amp["tilt_0p03deg", h]


def test_results_spectra_figure_labels_the_mesh_line():
    """The shared scenario figure reads GMF and shaft speeds from the metadata and labels the GMF line."""
    from gearbox_mbs.post.plotting import results_spectra_figure
    from gearbox_mbs.post.results import Results

    fs, gmf = 10000.0, 250.0
    t = np.arange(0, 1.0, 1 / fs)
    x = 1e3 + 200.0 * np.cos(2 * np.pi * gmf * t) + 30.0 * np.cos(2 * np.pi * 7.8125 * t)
    meta = {"mesh_frequency_hz": gmf, "scenario": {"speed_rpm": 600.0}, "steady_start": 0.2,
            "shaft_speed_ratios": {"input": 1.0, "output": -25 / 32}}
    res = Results(time=t, channels={"mesh_force.pinion-gear.L": x}, metadata=meta)
    fig = results_spectra_figure(res, ["mesh_force.pinion-gear.L"], unit="N", time_trace=True)
    texts = [a.get_text() for ax in fig.axes for a in ax.texts]
    assert "1xGMF" in texts and "1xf2" in texts and len(fig.axes) == 2
