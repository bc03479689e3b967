"""Field operating point 1 of seed 002/003: mesh frequency 226.2 Hz (steel-mill hot-rolling line).

Seed 002 §3.2: accelerometers on the housing of the mill gearbox, FFT of steady operation, "two typical
operating conditions (226.2 Hz and 177.13 Hz meshing frequencies)". With the 25-tooth pinion the mesh
frequency fixes the pinion speed: n₁ = 60·f_m / z₁ = 542.88 rpm (output 7.069 Hz). Not given and chosen
here: perfect gears (the field gearbox's errors are unknown) and the seed's simulated load, 560 kN·m
ramped over 0.2 s (the field torque is not reported). The seed's measured spectra are shown only as
figures; no numbers to compare against are given, so this case provides the simulated side of
``gearbox-mbs compare`` for a recording of that operating point.

Usage::

    gearbox-mbs run field_226hz --housing coarse --out field_226hz.npz   # tet10 housing
    gearbox-mbs compare field_226hz.npz MEASURED.csv --measured-channel acc --normalise gmf --out cmp226
"""

from __future__ import annotations

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.post.plotting import results_spectra_figure
from gearbox_mbs.simulation import Simulation

MESH_FREQUENCY_HZ = 226.2
Z_PINION = 25


def speed_rpm(mesh_frequency_hz: float = MESH_FREQUENCY_HZ) -> float:
    """Pinion speed [rpm] of a mesh frequency [Hz]: 60·f_m / z₁."""
    return 60.0 * mesh_frequency_hz / Z_PINION


def field_scenario(level: str, mesh_frequency_hz: float, name: str):
    """Baseline scenario (perfect gears) at the pinion speed of ``mesh_frequency_hz`` [Hz]."""
    sc = baseline.scenario(level)
    return sc.with_(name=name + ("-test" if level == "test" else ""), speed_rpm=speed_rpm(mesh_frequency_hz))


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenario(level: str = "coarse"):
    """Perfect gears at 542.88 rpm (GMF 226.2 Hz)."""
    return field_scenario(level, MESH_FREQUENCY_HZ, "field_226hz")


def housing_spectrum_figure(sc, mesh_frequency_hz: float):
    """Run ``sc`` on the coarse gearbox with the coarse housing (the prediction default element, tet10) and
    plot the spectrum of the first housing acceleration channel (the mesh force if there is none) up to
    4 × ``mesh_frequency_hz`` [Hz]."""

    res = Simulation(gearbox("coarse"), sc, housing="coarse").run()
    name = next((k for k in res.channels if k.startswith("housing_acc.")), "mesh_force.pinion-gear.L")
    return results_spectra_figure(res, [name], title=name, fmax_hz=4 * mesh_frequency_hz)


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    housing_spectrum_figure(scenario("full"), MESH_FREQUENCY_HZ)
    plt.show()
