"""Pitch deviations of the seed 002/003 herringbone pair drawn from an ISO 1328-1 tolerance class.

Every tooth of the pinion and of the gear gets a flank position deviation (single pitch deviations within
f_pT, cumulative within F_pT of ISO 1328-1:2013 class ``grade``, drawn with the recorded ``seed``:
:func:`gearbox_mbs.geometry.tooth_modifications.iso1328_pitch_deviations`). Both helix halves of a gear carry
the same deviations (the halves are cut on one blank) unless ``same_on_both_halves=False``, which draws the
right half separately. The deviations act on the drive flanks, per tooth pair (tooth pair n meets pinion
tooth n mod 25 and gear tooth n mod 32): the mesh force gets lines at the shaft frequencies and their
multiples and sidebands around the GMF; the pattern repeats after 800 mesh cycles (3.2 s at 600 rpm).
Everything else is the baseline (600 rpm, 560 kN·m output).

The quasi-static counterpart (loaded STE over the hunting period)::

    gearbox-mbs ste --z1 25 --z2 32 --mn 0.025 --beta-deg 26 --face-width 0.24 --torque 437500 \\
        --shape smooth --pitch-grade 6 --seed 20261222

Usage::

    gearbox-mbs run models/scenarios/pitch_errors.py --level coarse --housing rigid --out pitch_errors.npz
    python models/scenarios/pitch_errors.py        # mesh-force spectrum, coarse model, rigid housing
"""

from __future__ import annotations

from gearbox_mbs.catalog.gearboxes.seed002_gears import gear_pair
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.geometry.deviations import modification_deviations
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.tooth_modifications import FlankModification, iso1328_pitch_deviations
from gearbox_mbs.simulation import Simulation

MESH = "pinion-gear"
GRADE = 6                 # ISO 1328-1 flank tolerance class (1 … 11)
SEED = 20261222           # seed of the draw (recorded in the results metadata)

gearbox = baseline.gearbox    # the seed 002/003 gearbox at model size ``level``


def pitch_deviations(grade: int = GRADE, seed: int = SEED, same_on_both_halves: bool = True) -> tuple:
    """The HalfDeviation items with the drawn per-tooth deviations [m] of the pinion and the gear (pinion with
    ``seed``, gear with ``seed + 1``; the right halves with ``seed + 2``, ``seed + 3`` when drawn apart)."""
    geom = pair_geometry(gear_pair())
    mods = []
    for i, gear in enumerate(("pinion", "gear")):
        for j, half in enumerate(("L", "R")):
            s = seed + i + (0 if same_on_both_halves else 2 * j)
            dev, _ = iso1328_pitch_deviations(geom, gear, grade, s)
            mods.append(FlankModification(gear, half, pitch_deviation=dev))
    return modification_deviations(mods)


def scenario(level: str = "coarse", grade: int = GRADE, seed: int = SEED, same_on_both_halves: bool = True):
    """Baseline operating point with ISO 1328 class ``grade`` pitch deviations on both gears."""
    sc = baseline.scenario(level)
    return sc.with_(name="pitch_errors" + ("-test" if level == "test" else ""), seed=int(seed),
                    deviations={MESH: pitch_deviations(grade, seed, same_on_both_halves)})


def run_case(level: str = "coarse", housing: str = "rigid", formulation: str = "linear", grade: int = GRADE,
             pitch_seed: int = SEED, same_on_both_halves: bool = True, t_end_s: float | None = None, out=None,
             quiet: bool = True):
    """One run for ``gearbox-mbs sweep`` (e.g. over ``grade`` or ``pitch_seed``): the results saved to ``out``
    (returned), or the :class:`~gearbox_mbs.post.results.Results` when ``out`` is None."""
    sc = scenario(level, grade, pitch_seed, same_on_both_halves)
    res = Simulation(gearbox(level), sc, housing=housing, formulation=formulation, quiet=quiet,
                     t_end=t_end_s).run()
    if out is None:
        return res
    res.save(out)
    return out


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    from gearbox_mbs.post.plotting import results_spectra_figure

    res = run_case("coarse", t_end_s=1.5, quiet=False)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    results_spectra_figure(res, [f"mesh_force.{MESH}.L"], labels=[f"ISO 1328 class {GRADE}"], unit="N",
                           fmax_hz=800, ax=ax)
    plt.show()
