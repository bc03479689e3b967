"""Coast (overrun) scenario of the seed 002/003 gearbox: the output shaft pushes, the meshes run on their
back flanks.

The baseline operating point (600 rpm input, 560 kN·m ramped over 0.2 s, 1.5 s simulated) with the load
torque reversed (``torque < 0``): the speed-controlled input now brakes. Tooth friction is off — the core
models friction on the drive flank only and refuses coast with μ > 0. What a user sees: ``mesh_force`` < 0
(back-flank contact, force along the mirrored normal), ``contact_fraction`` = 0 (it counts the drive
flank), ``torque.input`` < 0; ``dte`` keeps its drive-flank reference, so its mean sits one backlash
(plus the centres' separation) below the forward one. Checks: ``tests/integration/test_coast_drive.py``,
``validation/gearbox_exudyn.md``.

Usage::

    gearbox-mbs run coast [--level test|coarse|full] [--t-end 0.3] [--out coast.npz]
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline

LEVELS = baseline.LEVELS


def gearbox(level: str = "coarse"):
    """The seed 002/003 gearbox at ``level`` without tooth friction (coast runs on the back flanks)."""
    sizes = {"test": (8, 8, 6), "coarse": (20, 21, 20), "full": (100, 106, 20)}
    if level not in sizes:
        raise ValueError(f"level = {level!r} is invalid: must be one of {list(LEVELS)}")
    n_in, n_out, n_sl = sizes[level]
    return seed.gearbox(input_elements=n_in, output_elements=n_out, slices_per_half=n_sl, friction=0.0)


def scenario(level: str = "coarse"):
    """The baseline scenario with the load torque reversed (coast / overrun)."""
    sc = baseline.scenario(level)
    return sc.with_(name=sc.name.replace("baseline", "coast"), torque=-abs(sc.torque))
