"""Lead crowning 0.02 mm on both flanks combined with the 0.2 mm eccentricity (seed 002 §5.1, Table 2).

Seed: the mesh force at the mesh frequency drops from 6371 N to 5273 N, the housing acceleration from 1444 to
1218 mm/s². Crowning as in :mod:`gearbox_mbs.catalog.scenarios.crowning_tilt` (both halves of the pinion, 0.02 mm at the
face ends, both flanks); eccentricity as in :mod:`gearbox_mbs.catalog.scenarios.eccentricity_0p2mm`.

Usage::

    gearbox-mbs run crowning_eccentricity [--level coarse] [--out crowning_ecc.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.catalog.scenarios.crowning_tilt import crowning_deviations, CROWNING_M
from gearbox_mbs.catalog.scenarios.eccentricity_0p2mm import eccentricity_deviation, ECCENTRICITY_M, MESH


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenario(level: str = "coarse", crowning_m: float = CROWNING_M, eccentricity_m: float = ECCENTRICITY_M):
    """Baseline operating point with the eccentric half (offset ``eccentricity_m`` [m]) and crowned teeth
    (``crowning_m`` [m] at the face ends)."""
    sc = baseline.scenario(level)
    return sc.with_(name="crowning_eccentricity" + ("-test" if level == "test" else ""),
                    deviations={MESH: (eccentricity_deviation(eccentricity_m),) + crowning_deviations(crowning_m)})


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import eccentricity_0p2mm

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for label, sc in (("eccentricity", eccentricity_0p2mm.scenario("full")), ("eccentricity + crowning", scenario("full"))):
        res = Simulation(gearbox("coarse"), sc, housing="rigid").run()
        results_spectra_figure(res, [f"mesh_force.{MESH}.L"], labels=[label], unit="N", fmax_hz=800, ax=ax)
    plt.show()
