"""Baseline scenario of the seed 002/003 gearbox: perfect gears, 600 rpm input, 560 kN·m output torque.

Operating point: the seed states 300 rpm input, but its GMF (250 Hz) and output shaft frequency
(7.81 Hz = 250/32) imply 600 rpm (250 Hz / 25 teeth = 10 Hz); 600 rpm is used so that the spectral lines
fall where the seed reports them (see gearbox_mbs/catalog/gearboxes/seed002_gearbox.py). The load is ramped over
0.2 s (seed) with a C¹ cosine ramp; 1.5 s are simulated (seed); the steady-state window starts at 0.3 s.

Levels (default ``"coarse"``, the speed default): ``"full"`` = the seed model (shafts 100/106 elements,
20 slices per half, 1.5 s);
``"coarse"`` = the same with shafts of 20/21 elements (validated against the full beams in validation/gearbox_exudyn.md: GMF force
−0.4 %, shaft frequencies < 0.7 %; ≈ 3× faster); ``"test"`` = a tiny model for the test-suite
(8/8 elements, 6 slices, 0.06 s with a 0.03 s ramp, numpy mesh path so no numba compilation).

Usage::

    gearbox-mbs run baseline [--t-end 0.3] [--out baseline.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings

LEVELS = ("test", "coarse", "full")


def gearbox(level: str = "coarse"):
    """The seed 002/003 gearbox at a model size ``level`` ('test', 'coarse' = 20/21 elements, 'full')."""
    if level == "test":
        return seed.gearbox(input_elements=8, output_elements=8, slices_per_half=6)
    if level == "coarse":
        return seed.gearbox(input_elements=20, output_elements=21, slices_per_half=20)
    if level == "full":
        return seed.gearbox()
    raise ValueError(f"level = {level!r} is invalid: must be one of {list(LEVELS)}")


def scenario(level: str = "coarse") -> Scenario:
    """The baseline (perfect gears) scenario."""
    if level == "test":
        return Scenario(name="baseline-test", speed_rpm=seed.SPEED_RPM, torque=seed.TORQUE_OUT, torque_ramp_s=0.03,
                        t_end=0.06, steady_start=0.04, solver=SolverSettings(jacobian_every_step=True, compiled=False))
    if level not in LEVELS:
        raise ValueError(f"level = {level!r} is invalid: must be one of {list(LEVELS)}")
    return Scenario(name="baseline", speed_rpm=seed.SPEED_RPM, torque=seed.TORQUE_OUT,
                    torque_ramp_s=seed.TORQUE_RAMP, t_end=1.5, steady_start=0.3, solver=SolverSettings())


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.simulation import Simulation

    res = Simulation(gearbox("coarse"), scenario("full").with_(t_end=0.4)).run()
    fig, ax = plt.subplots()
    for h in "LR":
        ax.plot(res.time, res[f"mesh_force.pinion-gear.{h}"] / 1e3, label=h)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mesh force [kN]")
    ax.legend()
    plt.show()
