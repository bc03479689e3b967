"""Eccentricity 0.2 mm of one half of the herringbone gear (seed 002 §4.2, seed 003 "Eccentricity Error").

Seed: "a radial eccentricity of 0.2 mm is applied to one half of the gear, altering the instantaneous centre
distance". An eccentric half turns its offset with its shaft, so our model puts a line at that shaft's
frequency into the mesh force (7.8125 Hz for the output gear). The seed instead reports a dominant
26.91 Hz line "related to the contact ratio" — not a shaft harmonic nor a sideband of this pair
(26.91/7.8125 = 3.44, 26.91/10 = 2.69); we do not impose it and report what the model gives.
Chosen here (not in the seed): the left half of the output gear, offset phase 0. Everything else is the
baseline (600 rpm, 560 kN·m over 0.2 s, 1.5 s).

Usage::

    gearbox-mbs run eccentricity_0p2mm [--level coarse] [--out ecc.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes.seed002_deviations import ECCENTRICITY_M, eccentricity_deviation
from gearbox_mbs.catalog.scenarios import baseline

MESH = "pinion-gear"
__all__ = ["MESH", "ECCENTRICITY_M", "eccentricity_deviation", "gearbox", "scenario"]


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenario(level: str = "coarse", eccentricity_m: float = ECCENTRICITY_M):
    """Baseline operating point with the eccentric half (offset ``eccentricity_m`` [m])."""
    sc = baseline.scenario(level)
    name = "eccentricity_0p2mm" if eccentricity_m == ECCENTRICITY_M else f"eccentricity_{eccentricity_m * 1e3:g}mm"
    return sc.with_(name=name + ("-test" if level == "test" else ""),
                    deviations={MESH: (eccentricity_deviation(eccentricity_m),)})


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure
    from gearbox_mbs.simulation import Simulation

    res = Simulation(gearbox("coarse"), scenario("full"), housing="rigid").run()
    results_spectra_figure(res, [f"mesh_force.{MESH}.L", f"mesh_force.{MESH}.R"], labels="LR", unit="N")
    plt.show()
