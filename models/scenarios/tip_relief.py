"""Tip relief on both gears of the seed 002/003 herringbone pair (everything else as the baseline).

Long linear tip relief (from the single-pair contact boundary to the tip, the classic design of Harris 1958)
of ``tip_relief_um`` on every flank of the pinion and the gear, both helix halves, optionally with lead
crowning. Amounts are transverse, along the base tangent, as ISO 21771 gives them and `gearbox-mbs ste`
takes them (``--tip-relief-um``); they act on the drive flanks. In the dynamics they enter the sliced mesh
element as per-slice gaps (:class:`gearbox_mbs.geometry.deviations.HalfDeviation` ``modification``), in both
formulations.

The quasi-static counterpart of this scenario (loaded STE, its harmonics and the contact pattern)::

    gearbox-mbs ste --z1 25 --z2 32 --mn 0.025 --beta-deg 26 --face-width 0.24 --torque 437500 \\
        --shape smooth --tip-relief-um 40

Usage::

    gearbox-mbs run models/scenarios/tip_relief.py --level coarse --housing rigid --out tip_relief.npz
    gearbox-mbs sweep models/sweeps/tip_relief.toml        # the relief amount swept (run_case below)
    python models/scenarios/tip_relief.py                  # spectra for 0 and 40 µm (coarse, rigid housing)

Edit the constants or call ``scenario(level, tip_relief_um=..., ...)`` from your own script.
"""

from __future__ import annotations

from dataclasses import replace

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.geometry.deviations import modification_deviations
from gearbox_mbs.geometry.tooth_modifications import symmetric_modifications
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.catalog.gearboxes.seed002_deviations import crowning_deviations, tilt_deviation

MESH = "pinion-gear"
TIP_RELIEF_UM = 40.0          # amount at the tip of each gear [µm], transverse
TIP_RELIEF_SHAPE = "linear"   # or "parabolic"
LEAD_CROWNING_UM = 0.0        # drive-flank lead crowning of the modification, transverse [µm] (0 = none)
SEED_CROWNING_UM = 0.0        # the seed's crowning deviation (seed002_deviations.crowning_deviations, both flanks) [µm]
TILT_DEG = 0.0                # the seed's axis tilt (seed002_deviations.tilt_deviation: output gear, half L, rotating) [°]


def gearbox(level: str = "coarse", friction: float | None = None):
    """The seed 002/003 gearbox at model size ``level`` (as the baseline); ``friction`` [-] replaces the
    seed's tooth friction coefficient μ = 0.15 (0 = frictionless teeth: only the transmission error excites)."""
    gb = baseline.gearbox(level)
    if friction is None:
        return gb
    return replace(gb, meshes=tuple(replace(m, friction=float(friction)) for m in gb.meshes))


def tip_relief_deviations(tip_relief_um: float = TIP_RELIEF_UM, tip_relief_shape: str = TIP_RELIEF_SHAPE,
                          lead_crowning_um: float = LEAD_CROWNING_UM, seed_crowning_um: float = SEED_CROWNING_UM,
                          tilt_deg: float = TILT_DEG, gears=("pinion", "gear")) -> tuple:
    """The deviations of this scenario (tuple of HalfDeviation): long tip relief ``tip_relief_um`` [µm] of
    shape ``tip_relief_shape`` and lead crowning ``lead_crowning_um`` [µm] on both halves of ``gears``, plus
    the seed's crowning ``seed_crowning_um`` [µm] (gap at the face ends, pinion, both flanks) and the seed's
    tilt ``tilt_deg`` [°] if not 0."""
    amounts = dict(tip_relief=tip_relief_um * 1e-6, tip_relief_shape=tip_relief_shape,
                   lead_crowning=lead_crowning_um * 1e-6)
    mods = [m for m in symmetric_modifications(gears=gears, **amounts) if not m.is_zero]
    devs = modification_deviations(mods)
    if seed_crowning_um:
        devs += crowning_deviations(seed_crowning_um * 1e-6)
    if tilt_deg:
        devs += (tilt_deviation(tilt_deg),)
    return devs


def scenario(level: str = "coarse", tip_relief_um: float = TIP_RELIEF_UM, tip_relief_shape: str = TIP_RELIEF_SHAPE,
             lead_crowning_um: float = LEAD_CROWNING_UM, seed_crowning_um: float = SEED_CROWNING_UM,
             tilt_deg: float = TILT_DEG):
    """Baseline operating point (600 rpm, 560 kN·m output) with tip relief on both gears."""
    sc = baseline.scenario(level)
    return sc.with_(name="tip_relief" + ("-test" if level == "test" else ""),
                    deviations={MESH: tip_relief_deviations(tip_relief_um, tip_relief_shape, lead_crowning_um,
                                                            seed_crowning_um, tilt_deg)})


def run_case(level: str = "coarse", housing: str = "rigid", formulation: str = "linear",
             tip_relief_um: float = TIP_RELIEF_UM, tip_relief_shape: str = TIP_RELIEF_SHAPE,
             lead_crowning_um: float = LEAD_CROWNING_UM, seed_crowning_um: float = SEED_CROWNING_UM,
             tilt_deg: float = TILT_DEG, speed_rpm: float | None = None, t_end_s: float | None = None, friction: float | None = None, out=None,
             quiet: bool = True):
    """One run for ``gearbox-mbs sweep`` (the sweep's parameters are these keywords): the results saved to
    ``out`` (returned), or the :class:`~gearbox_mbs.post.results.Results` when ``out`` is None.
    ``speed_rpm`` [rpm] replaces the baseline's 600 rpm, ``t_end_s`` [s] its end time, ``friction`` [-] the
    tooth friction coefficient (see :func:`gearbox`)."""
    sc = scenario(level, tip_relief_um, tip_relief_shape, lead_crowning_um, seed_crowning_um, tilt_deg)
    if speed_rpm is not None:
        sc = sc.with_(speed_rpm=float(speed_rpm))
    res = Simulation(gearbox(level, friction), sc, housing=housing, formulation=formulation, quiet=quiet,
                     t_end=t_end_s).run()
    if out is None:
        return res
    res.save(out)
    return out


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for um in (0.0, TIP_RELIEF_UM):
        res = run_case("coarse", tip_relief_um=um, t_end_s=0.6, quiet=False)
        results_spectra_figure(res, [f"mesh_force.{MESH}.L"], labels=[f"tip relief {um:g} µm"], unit="N",
                               fmax_hz=800, ax=ax)
    plt.show()
