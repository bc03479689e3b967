"""Tilt sweep: axis tilt 0 … 0.03° of one half (the half and tilt of :mod:`gearbox_mbs.catalog.scenarios.tilt_0p03deg`).

Computes, per tilt, the lines the seed discusses: the mesh force of each half at the mesh frequency and at
the output shaft frequency (7.81 Hz at 600 rpm), the L/R phase of that low-frequency line, and (with a
flexible housing) the largest housing acceleration at the mesh frequency — all from the steady-state window
with :mod:`gearbox_mbs.post.signal`. The same sweep runs in parallel and resumably through
``gearbox-mbs sweep tilt_sweep``; this script is the direct, sequential version.

Usage::

    python -m gearbox_mbs.catalog.scenarios.tilt_sweep          # coarse model, rigid housing, plots the trend
    gearbox-mbs run tilt_sweep  # runs the largest tilt only (scenario(level))
"""

from __future__ import annotations

import numpy as np

from gearbox_mbs.catalog.scenarios import baseline, tilt_0p03deg
from gearbox_mbs.post import signal as sig
from gearbox_mbs.simulation import Simulation

TILTS_DEG = tuple(float(v) for v in np.linspace(0.0, 0.03, 7))    # 0, 0.005, …, 0.03°
MESH = tilt_0p03deg.MESH


gearbox = baseline.gearbox  # the seed 002/003 gearbox at model size ``level`` (same sizes as the baseline)


def scenarios(level: str = "coarse", tilts_deg=TILTS_DEG) -> list:
    """One scenario per tilt [°] (tilt 0 = the baseline)."""
    return [tilt_0p03deg.scenario(level, tilt_deg=t) if t else baseline.scenario(level) for t in tilts_deg]


def scenario(level: str = "coarse"):
    """The largest tilt of the sweep (so that ``gearbox-mbs run`` has one case to run)."""
    return scenarios(level, TILTS_DEG[-1:])[0]


def line_metrics(res, mesh: str = MESH) -> dict:
    """Spectral lines of one result: amplitudes [N], [m/s²] and the L/R phase [°] of the shaft line.

    Parameters
    ----------
    res : :class:`gearbox_mbs.post.results.Results`
        A finished run (metadata with ``mesh_frequency_hz``, ``steady_start``, ``shaft_speed_ratios``).
    mesh : str
        Gear pair name of the channels.
    """
    info = res.info
    gmf, f_out, t0 = float(info.mesh_frequency_hz), float(info.shaft_frequency_hz("output")), float(info.steady_start_s)
    fs = 1.0 / float(res.time[1] - res.time[0])

    def steady(name):
        return sig.steady_window(res[name], fs, t0, t0_s=float(res.time[0]))
    out = {"mesh_frequency_hz": gmf, "output_shaft_hz": f_out}
    xs = {}
    for h in "LR":
        x = xs[h] = steady(f"mesh_force.{mesh}.{h}")
        spec = sig.amplitude_spectrum(x, fs)
        out[f"mesh_force_gmf_{h}_n"] = spec.amplitude_at(gmf).amplitude
        resolvable = spec.df_hz < 0.5 * f_out
        out[f"mesh_force_fout_{h}_n"] = spec.amplitude_at(f_out).amplitude if resolvable else float("nan")
    out["lr_phase_fout_deg"] = float(np.degrees(sig.cross_phase(xs["L"], xs["R"], fs, f_out))) \
        if len(xs["L"]) / fs > 2.0 / f_out else float("nan")
    acc = [k for k in res.channels if k.startswith("housing_acc.")]
    out["housing_acc_gmf_ms2"] = max((sig.amplitude_spectrum(steady(k), fs).amplitude_at(gmf).amplitude
                                      for k in acc), default=float("nan"))
    return out


def run_sweep(level: str = "coarse", housing: str = "rigid", tilts_deg=TILTS_DEG, quiet: bool = False,
              t_end: float | None = None) -> list[dict]:
    """Run every tilt and return one row of :func:`line_metrics` per tilt (plus ``tilt_deg``, ``status``)."""

    rows = []
    gb = gearbox(level)
    for t, sc in zip(tilts_deg, scenarios(level, tilts_deg)):
        res = Simulation(gb, sc, housing=housing, quiet=quiet, t_end=t_end).run()
        row = {"tilt_deg": t, "status": res.status}
        if res.ok:
            row.update(line_metrics(res))
        rows.append(row)
    return rows


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    rows = run_sweep()
    t = [r["tilt_deg"] for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for h in "LR":
        a1.plot(t, [r.get(f"mesh_force_gmf_{h}_n", np.nan) for r in rows], "o-", label=f"{h} at GMF")
        a2.plot(t, [r.get(f"mesh_force_fout_{h}_n", np.nan) for r in rows], "o-", label=f"{h} at f_out")
    for a in (a1, a2):
        a.set_xlabel("tilt [°]")
        a.set_ylabel("mesh force amplitude [N]")
        a.legend()
    plt.show()
