"""Run-up of the seed 002/003 gearbox: the input speed ramps linearly from 100 to 900 rpm under the seed load.

Perfect gears, 560 kN·m output torque ramped in 0.2 s (C¹ cosine) while the drive holds 100 rpm, then constant;
the drive speed reference ramps linearly 100 → 900 rpm from 0.3 s to 4.3 s (200 rpm/s, GMF 41.7 → 375 Hz at
83 Hz/s), 4.4 s simulated. Meant for the linear formulation (``gearbox-mbs run runup``, rigid housing by
default) and an order-tracked waterfall (:mod:`gearbox_mbs.post.order_tracking`) beside the harmonic speed
sweep (:mod:`gearbox_mbs.frequency.harmonic`); write-up: validation/runup.md.

Levels (as :mod:`~gearbox_mbs.catalog.scenarios.baseline`): ``"full"`` and ``"coarse"`` the run-up above on the
seed / 20-21-element shafts (40 steps per mesh period at 900 rpm: 66 000 steps; coarse, linear formulation,
rigid housing: ≈ 2 min on 2 shared cores); ``"test"`` the test-suite model (8/8 elements, 6 slices, numpy mesh
path) with the same speeds in a 0.25 s ramp after a 0.03 s load ramp and a 0.05 s hold (0.3 s, 4 500 steps,
≈ 10 s).

Usage::

    gearbox-mbs run runup [--level test|coarse|full] [--out runup.npz]
    python -m gearbox_mbs.catalog.scenarios.runup [--level coarse] [--out runup.npz] [--plot runup.png]
        [--channel mesh_force.pinion-gear.L]      # runs it and writes the order waterfall beside the results
    python -m gearbox_mbs.catalog.scenarios.runup --results runup.npz --harmonic --plot runup.png
        # an earlier run's waterfall beside the harmonic speed sweep (rigid housing), with a Markdown table
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.errors import check_real
from gearbox_mbs.frequency.harmonic import harmonic_sweep
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.inputs.scenario import Scenario, ramp, ramp_integral
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.io import save_figure_atomic
from gearbox_mbs.post.results import Results
from gearbox_mbs.post.order_tracking import order_cuts_figure, order_waterfall, waterfall_figure
from gearbox_mbs.simulation import Simulation

LEVELS = baseline.LEVELS
#: speed range of the run-up [1/min]
SPEED_START_RPM, SPEED_END_RPM = 100.0, 900.0
#: channel of the waterfall written by :func:`main`
CHANNEL = "mesh_force.pinion-gear.L"


@dataclass(frozen=True)
class RunUpScenario(Scenario):
    """A :class:`~gearbox_mbs.inputs.scenario.Scenario` whose drive speed reference starts at
    ``speed_start_rpm``, holds it for ``speed_hold_s`` and then ramps **linearly** to ``speed_rpm`` within
    ``speed_ramp_s`` [s] (the load torque keeps the scenario's ``torque_ramp_s`` and ``ramp_shape``);
    ``speed_ramp_s`` = 0 is the constant speed ``speed_rpm``.

    Parameters (beyond Scenario's)
    ------------------------------
    speed_start_rpm : drive speed at t = 0 [1/min] (> 0, ≤ speed_rpm)
    speed_hold_s : time at the start speed before the ramp [s] (e.g. the load ramp)
    """

    speed_start_rpm: float = SPEED_START_RPM
    speed_hold_s: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        check_real("speed_start_rpm", self.speed_start_rpm, 0.0, self.speed_rpm, lo_open=True, unit="1/min")
        check_real("speed_hold_s", self.speed_hold_s, 0.0, 1e3, unit="s")

    def drive_reference(self, t: float) -> tuple[float, float]:
        """Reference angle [rad] and speed [rad/s] of the drive shaft at ``t`` [s] (``speed_ramp_s`` = 0: the
        constant speed ``speed_rpm``, as a Scenario without ramp — e.g. the frequency domain's linearisation)."""
        om1 = self.omega
        if self.speed_ramp_s <= 0:
            return om1 * t, om1
        om0 = om1 * self.speed_start_rpm / self.speed_rpm
        tr = max(t - self.speed_hold_s, 0.0)
        return (om0 * t + (om1 - om0) * ramp_integral(tr, self.speed_ramp_s, "linear"),
                om0 + (om1 - om0) * ramp(tr, self.speed_ramp_s, "linear"))

    @property
    def steady_window_start(self) -> float:
        """Start of the analysed window [s]: the end of the load ramp + 0.05 s (speed still at its start)."""
        if self.steady_start is not None:
            return self.steady_start
        return min(self.torque_ramp_s + 0.05, 0.5 * self.t_end)

    def describe(self) -> dict:
        d = super().describe()
        d.update(speed_start_rpm=self.speed_start_rpm, speed_hold_s=self.speed_hold_s, speed_ramp_shape="linear")
        return d


def gearbox(level: str = "coarse"):
    """The seed 002/003 gearbox at a model size ``level`` (as the baseline scenario)."""
    return baseline.gearbox(level)


def scenario(level: str = "coarse") -> RunUpScenario:
    """The run-up 100 → 900 rpm (module docstring)."""
    if level == "test":
        return RunUpScenario(name="runup-test", speed_rpm=SPEED_END_RPM, speed_start_rpm=SPEED_START_RPM,
                             speed_hold_s=0.05, speed_ramp_s=0.25, torque=seed.TORQUE_OUT, torque_ramp_s=0.03,
                             t_end=0.3, solver=SolverSettings(jacobian_every_step=True, compiled=False))
    if level not in LEVELS:
        raise ValueError(f"level = {level!r} is invalid: must be one of {list(LEVELS)}")
    return RunUpScenario(name="runup", speed_rpm=SPEED_END_RPM, speed_start_rpm=SPEED_START_RPM, speed_hold_s=0.3,
                         speed_ramp_s=4.0, torque=seed.TORQUE_OUT, torque_ramp_s=seed.TORQUE_RAMP, t_end=4.4,
                         solver=SolverSettings())


def runup_waterfall(res, channel: str = CHANNEL, revs_per_slice: float | None = None):
    """:class:`~gearbox_mbs.post.order_tracking.OrderWaterfall` of ``channel`` of a run-up's results against the
    drive shaft, from the end of the load ramp (``steady_start``); slices of ``revs_per_slice`` [rev] (default 1,
    0.5 for a record under 1 s), overlap 0.75."""
    revs = revs_per_slice or (1.0 if res.time[-1] > 1.0 else 0.5)
    return order_waterfall(res, channel, t_start_s=res.info.steady_start_s or 0.0,
                           revs_per_slice=revs, overlap=0.75)


def harmonic_reference(level: str, speeds_rpm, channel: str = CHANNEL, housing=None, method: str = "periodic",
                       points_per_cycle: int | None = None):
    """The harmonic speed sweep (:func:`gearbox_mbs.frequency.harmonic.harmonic_sweep`) of the run-up's gearbox
    at ``level`` and its load, linearised at the run-up's final speed, at ``speeds_rpm`` [1/min] →
    ``({"1xGMF": (speeds_rpm, amplitudes [channel unit]), …}, sweep)``."""
    sc = scenario(level).with_(speed_ramp_s=0.0)          # constant final speed: the linearisation's
    st = loaded_state(linear_model(gearbox(level), sc, housing=housing), points_per_cycle)
    sw = harmonic_sweep(st, speeds_rpm, method=method)
    ref = {f"{h}xGMF": (sw.speed_rpm, sw.amplitude(channel, f"{h}xGMF")) for h in (1, 2, 3, 4)}
    return ref, sw


def compare_table(res, wf, ref: dict, sw, speeds_rpm=(300.0, 450.0, 600.0, 750.0, 900.0),
                  band_rpm=(250.0, 880.0)) -> str:
    """Markdown tables of the run-up's GMF order cuts against the harmonic sweep ``ref`` (:func:`harmonic_reference`
    at the slices' speeds): the slices nearest ``speeds_rpm`` [1/min], the statistics of the difference over the
    slices within ``band_rpm`` [1/min], the speeds of the largest line in each, and the contact kept."""
    rows = ["| speed [rpm] | line | run-up | harmonic | diff [%] |", "|---:|---|---:|---:|---:|"]
    stats = ["| line | median abs diff [%] | 90 % of slices within [%] | largest abs diff [%] at [rpm] | "
             "speed of the largest amplitude: run-up / harmonic [rpm] |", "|---|---:|---:|---:|---:|"]
    band = (wf.speed_rpm >= band_rpm[0]) & (wf.speed_rpm <= band_rpm[1])
    for h in (1, 2, 3, 4):
        lab = f"{h}xGMF"
        cut, theirs = wf.order_cut(h * wf.gmf_order), ref[lab][1]
        d = 100 * (cut / theirs - 1)
        for rpm in speeds_rpm:
            i = int(np.argmin(np.abs(wf.speed_rpm - rpm)))
            rows.append(f"| {wf.speed_rpm[i]:.0f} | {lab} | {cut[i]:.4g} | {theirs[i]:.4g} | {d[i]:+.1f} |")
        db = np.abs(d[band])
        j = int(np.argmax(db))
        stats.append(f"| {lab} | {np.median(db):.1f} | {np.percentile(db, 90):.1f} | {d[band][j]:+.1f} at "
                     f"{wf.speed_rpm[band][j]:.0f} | {wf.speed_rpm[band][np.argmax(cut[band])]:.0f} / "
                     f"{wf.speed_rpm[band][np.argmax(theirs[band])]:.0f} |")
    cf = min(float(res[k][res.time >= wf.time_s[0]].min()) for k in res.channels if k.startswith("contact_fraction."))
    tail = (f"least contact fraction of the run-up over the analysed span: {cf:.3f}; harmonic sweep: contact lost at "
            f"{int(np.sum(sw.contact_lost))} of {len(sw.contact_lost)} speeds, least dynamic slice force over its "
            f"static value {float(np.min(sw.min_slice_force_ratio)):.2f}")
    return "\n".join(rows) + "\n\n" + "\n".join(stats) + "\n\n" + tail


def waterfall_png(res, path, channel: str = CHANNEL, revs_per_slice: float | None = None,
                  reference: dict | None = None) -> str:
    """Order waterfall and GMF order cuts of ``channel`` of a run-up's results (beside ``reference``
    {label: (speed_rpm, amplitude)}, e.g. :func:`harmonic_reference`), written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wf = runup_waterfall(res, channel, revs_per_slice)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    waterfall_figure(wf, ax=axes[0])
    order_cuts_figure(wf, reference=reference, ax=axes[1])
    out = save_figure_atomic(fig, path, dpi=100)
    plt.close(fig)
    return str(out)


def main(argv=None) -> int:
    """Run the run-up (linear formulation, rigid housing unless ``--housing``), save the results and, with
    ``--plot``, the order waterfall of ``--channel`` beside them."""
    p = argparse.ArgumentParser(prog="python -m gearbox_mbs.catalog.scenarios.runup", description=__doc__.split("\n")[0])
    p.add_argument("--level", default="coarse", choices=LEVELS)
    p.add_argument("--housing", default="rigid", choices=("rigid", "coarse", "full"))
    p.add_argument("--out", default="runup.npz")
    p.add_argument("--plot", default=None, help="order waterfall PNG (default: none)")
    p.add_argument("--channel", default=CHANNEL)
    p.add_argument("--t-end", type=float, default=None)
    p.add_argument("--steps-per-mesh", type=int, default=None, help="time steps per mesh period at 900 rpm (default 40)")
    p.add_argument("--spectral-radius", type=float, default=None, help="generalized-α ρ∞ (default 0.8)")
    p.add_argument("--results", default=None, help="an earlier run's results FILE.npz (no new run)")
    p.add_argument("--harmonic", action="store_true",
                   help="beside the harmonic sweep (rigid housing) at the slices' speeds; prints the table")
    a = p.parse_args(argv)
    if a.results:
        res = Results.load(a.results)
    else:
        sc = scenario(a.level)
        changes = {k: v for k, v in (("steps_per_mesh", a.steps_per_mesh), ("spectral_radius", a.spectral_radius))
                   if v is not None}
        sc = sc.with_(solver=sc.solver.with_(**changes)) if changes else sc
        res = Simulation(gearbox(a.level), sc, housing=a.housing, formulation="linear", t_end=a.t_end).run()
        path = res.save(a.out)
        print(f"{res.status}: {res.stats.get('steps')} steps in {res.stats.get('wall_s', 0):.1f} s; wrote {path}")
    ref = None
    if a.harmonic:
        wf = runup_waterfall(res, a.channel)
        ref, sw = harmonic_reference(a.level, wf.speed_rpm, a.channel)
        print(compare_table(res, wf, ref, sw))
    if a.plot:
        print(f"wrote {waterfall_png(res, Path(a.plot), a.channel, reference=ref)}")
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
