"""Seed 001 power split on the Exudyn core: perfect gears, G3 driven at 3000 r/min, outputs G1 and G5 loaded.

Convention of :mod:`gearbox_mbs.catalog.scenarios.baseline`: ``gearbox(level)`` → GearTrain, ``scenario(level)`` →
Scenario. Levels:

* ``'test'`` — 6 beam elements per shaft (7 with the key points), 6 slices per half, 20 steps per mesh
  period, drive and loads at the half centres (``coupling='half'``), 10 ms ramp, 0.08 s, window from
  0.055 s. The controller then sits on G3 and settles within ≈ 50 ms, but its derivative gain damps G3's
  1.1 kHz torsional mode: this level is for means, balances and line frequencies, not GMF amplitudes;
* ``'coarse'`` (default) — 16 elements per shaft, 12 slices per half, 40 steps per mesh period
  (Δt = 15.6 µs), drive and loads at the shaft ends (``coupling='end'``: G3 isolated from the
  controller at 1600 Hz by its 0.14 m drive stub), 50 ms ramp, 0.25 s, window from 0.15 s;
* ``'full'`` — 32 elements per shaft, 20 slices per half, otherwise as 'coarse', 0.4 s, window from 0.2 s.

Load: the seed's input torque 3183 N·m × 105/32 = 10 444 N·m in total, half on each output shaft
(``GearTrain.load_shares`` equal), C¹ cosine ramp; G3 speed-controlled (the core's PD drive, 20 Hz on
the train inertia). The start is not at equilibrium: with ``coupling='end'`` the drive stub and the
controller form an ≈ 18 Hz mode (ζ ≈ 0.45) that the ramp excites; the 50 ms ramp (≈ its period) keeps
the residue small, and it has decayed by 0.15 s.

Usage::

    gearbox-mbs run power_split [--level test|coarse|full] [--t-end S] [--out power_split.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings

LEVELS = ("test", "coarse", "full")
#: load torque of each output shaft [N·m] (equal split)
OUTPUT_TORQUE = seed.pinion_torques()["G1-G2"]
#: total load torque, divided equally between G1 and G5 by the core [N·m]
TOTAL_OUTPUT_TORQUE = 2.0 * OUTPUT_TORQUE
_SIZE = {"test": (6, 6), "coarse": (16, 12), "full": (32, 20)}     # (elements per shaft, slices per half)
_TIME = {"test": (0.08, 0.01, 0.055), "coarse": (0.25, 0.05, 0.15), "full": (0.4, 0.05, 0.2)}  # t_end, ramp, steady
_STEPS = {"test": 20, "coarse": 40, "full": 40}     # steps per mesh period


def _check(level: str) -> None:
    if level not in LEVELS:
        raise ValueError(f"level = {level!r} is invalid: must be one of {list(LEVELS)}")


def gearbox(level: str = "coarse", **changes):
    """The seed 001 train at a model size ``level``; ``changes`` go to :func:`seed.gearbox`."""
    _check(level)
    n_el, n_sl = _SIZE[level]
    kw = dict(n_elements=n_el, slices_per_half=n_sl, coupling="half" if level == "test" else "end")
    kw.update(changes)
    return seed.gearbox(**kw)


def scenario(level: str = "coarse") -> Scenario:
    """Perfect gears at the seed's operating point."""
    _check(level)
    t_end, ramp, steady = _TIME[level]
    return Scenario(name=f"power-split-{level}", speed_rpm=seed.INPUT_SPEED_RPM, torque=TOTAL_OUTPUT_TORQUE,
                    torque_ramp_s=ramp, t_end=t_end, steady_start=steady,
                    solver=SolverSettings(steps_per_mesh=_STEPS[level]))


if __name__ == "__main__":
    from gearbox_mbs.simulation import Simulation

    res = Simulation(gearbox("coarse"), scenario("coarse")).run()
    print(res.status, {k: round(res.mean(k), 1) for k in res.channels if k.startswith("mesh_force.")})
