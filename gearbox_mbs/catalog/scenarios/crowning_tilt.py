"""Lead crowning 0.02 mm on both flanks combined with the 0.03° axis tilt (seed 002 §5.1, Table 2).

Seed: "a drum amount of 0.02 mm is applied to both tooth surfaces"; the mesh force at the mesh frequency
drops from 7019 N to 5411 N and the housing acceleration from 1433 to 1207 mm/s². The crowning is put on
both halves of the pinion (the gap function adds the two gears' crowning, so one gear carrying all of it is
equivalent); 0.02 mm is the gap at the ends of each half's face width; it acts on both flanks. The tilt is
that of :mod:`gearbox_mbs.catalog.scenarios.tilt_0p03deg`. Everything else is the baseline.

Usage::

    gearbox-mbs run crowning_tilt [--level coarse] [--out crowning_tilt.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes.seed002_deviations import CROWNING_M, crowning_deviations
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.catalog.scenarios.tilt_0p03deg import MESH, TILT_DEG, tilt_deviation

__all__ = ["CROWNING_M", "crowning_deviations", "gearbox", "scenario"]


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenario(level: str = "coarse", crowning_m: float = CROWNING_M, tilt_deg: float = TILT_DEG):
    """Baseline operating point with the tilted half (``tilt_deg`` [°]) and crowned teeth (``crowning_m`` [m]
    at the face ends)."""
    sc = baseline.scenario(level)
    return sc.with_(name="crowning_tilt" + ("-test" if level == "test" else ""),
                    deviations={MESH: (tilt_deviation(tilt_deg),) + crowning_deviations(crowning_m)})


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import tilt_0p03deg

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for label, sc in (("tilt", tilt_0p03deg.scenario("full")), ("tilt + crowning", scenario("full"))):
        res = Simulation(gearbox("coarse"), sc, housing="rigid").run()
        results_spectra_figure(res, [f"mesh_force.{MESH}.L"], labels=[label], unit="N", fmax_hz=800, ax=ax)
    plt.show()
