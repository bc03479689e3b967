"""Axis tilt 0.03° on one half of the herringbone gear (seed 002 §4.1, seed 003 "Axis Tilt Error").

Seed: "an axis tilt error of 0.03° is introduced to one half of herringbone gear, simulating misalignment
during installation"; the mesh force then shows "a prominent rotational frequency peak (7.81 Hz)" and
sidebands around the mesh frequency. 7.81 Hz = 250 Hz / 32 is the rotation of the 32-tooth output gear, so
the tilted half is the **left half of the output gear**, tilted **in the plane of action**, and the tilt
**turns with the gear** (a half mounted askew on its shaft wobbles once per revolution). A tilt fixed in
space would add a constant load shift but no 7.81 Hz line. Which half and which plane are not given by the
seed; both are arguments here. Everything else is the baseline (600 rpm, 560 kN·m over 0.2 s, 1.5 s).

Usage::

    gearbox-mbs run tilt_0p03deg [--level coarse] [--housing coarse] [--out tilt.npz]
    gearbox-mbs spectrum tilt.npz --channel mesh_force.pinion-gear.L
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes.seed002_deviations import TILT_DEG, tilt_deviation
from gearbox_mbs.catalog.scenarios import baseline

MESH = "pinion-gear"
__all__ = ["MESH", "TILT_DEG", "tilt_deviation", "gearbox", "scenario"]


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenario(level: str = "coarse", tilt_deg: float = TILT_DEG):
    """Baseline operating point with the tilted half (``tilt_deg`` [°])."""
    sc = baseline.scenario(level)
    name = "tilt_0p03deg" if tilt_deg == TILT_DEG else f"tilt_{tilt_deg:g}deg"
    return sc.with_(name=name + ("-test" if level == "test" else ""),
                    deviations={MESH: (tilt_deviation(tilt_deg),)})


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure
    from gearbox_mbs.simulation import Simulation

    res = Simulation(gearbox("coarse"), scenario("full"), housing="rigid").run()
    results_spectra_figure(res, [f"mesh_force.{MESH}.L", f"mesh_force.{MESH}.R"], labels="LR", unit="N",
                           time_trace=True)
    plt.show()
