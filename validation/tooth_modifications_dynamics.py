"""Numbers of validation/tooth_modifications_dynamics.md: tip relief in the dynamics against the loaded STE.

1. Quasi-static, seed 002/003 pair at T1 = 437.5 kN·m, 'smooth' shape, 20 slices per half (the coarse
   dynamic model's mesh), floating pinion: the loaded STE of ``loaded_contact`` (per tooth pair, the
   reference; the same numbers as ``gearbox-mbs ste --shape smooth --slices 20``) and the static TE of the
   slice law the dynamics uses (``static_load_distribution`` with ``HalfDeviation.modification``), 1×GMF
   amplitude and peak-to-peak, per tip-relief amount.
2. Dynamic: the results files of the sweep ``models/sweeps/tip_relief.toml`` (folder given as argument):
   1×GMF amplitude of the mesh force and of the DTE of each half, from a least-squares fit of the gear
   lines on the uniform part of the steady window; with a flexible housing also the largest 1×GMF vector
   amplitude of the housing sensors.

    python validation/tooth_modifications_dynamics.py [out/sweeps/tip_relief_rigid]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog.gearboxes.seed002_gears import gear_pair
from gearbox_mbs.geometry.deviations import modification_deviations
from gearbox_mbs.geometry.load_distribution import static_load_distribution
from gearbox_mbs.geometry.loaded_contact import loaded_contact
from gearbox_mbs.geometry.slices import herringbone_slices
from gearbox_mbs.geometry.tooth_modifications import symmetric_modifications
from gearbox_mbs.io import load_npz
from gearbox_mbs.post import signal as sig

T1 = 560e3 * 25 / 32
AMOUNTS_UM = (0.0, 40.0, 80.0, 120.0, 160.0, 200.0, 220.0, 240.0, 260.0, 300.0, 340.0)
N_POS = 64


def h1(x):
    """1×GMF amplitude of a one-cycle record x (P,) [unit of x]."""
    return 2.0 * abs(np.fft.rfft(x)[1]) / len(x)


def static_table(n_slices=20):
    sl = herringbone_slices(gear_pair(), n_slices, shape="smooth")
    rows = []
    for c in AMOUNTS_UM:
        mods = [m for m in symmetric_modifications(tip_relief=c * 1e-6) if not m.is_zero]
        lc = loaded_contact(sl, T1, mods, n_positions=N_POS)
        devs = modification_deviations(mods)
        x = np.array([static_load_distribution(sl, T1, devs, mesh_phase=p).approach for p in lc.mesh_phase])
        lifted = int((lc.points["force"] <= 0).sum())
        rows.append(dict(tip_relief_um=c, ste_h1_um=h1(lc.approach) * 1e6, ste_pp_um=np.ptp(lc.approach) * 1e6,
                         ste_mean_um=lc.ste_mean * 1e6, slice_h1_um=h1(x) * 1e6, slice_pp_um=np.ptp(x) * 1e6,
                         max_diff_um=np.abs(x - lc.approach).max() * 1e6,
                         lifted_share=lifted / len(lc.points["force"])))
    return rows


def _uniform_tail(t):
    """Index range of the longest run of equal steps (the adaptive step may leave a short last step)."""
    d = np.diff(t)
    ok = np.abs(d - np.median(d)) < 1e-6 * np.median(d)
    end = len(t) - 1
    while end > 0 and not ok[end - 1]:
        end -= 1
    start = end
    while start > 0 and ok[start - 1]:
        start -= 1
    return start, end + 1


def dynamic_table(folder: Path):
    rows = []
    for f in sorted(folder.glob("cases/*.json")):
        rec = json.loads(f.read_text())
        npz = f.with_suffix("") / "results.npz"
        if not npz.is_file():
            continue
        arrays, meta = load_npz(npz)
        t = arrays["time"]
        fm = float(meta["mesh_frequency_hz"])
        t0 = float(meta["scenario"]["steady_start"])
        a, b = _uniform_tail(t)
        win = np.arange(a, b)
        win = win[t[win] >= t0]
        shafts = {"input": fm / 25.0, "output": fm / 32.0}
        row = dict(rec["varied"], status=rec["status"])
        for half in "LR":
            for ch, key, scale in (("mesh_force", "force_h1_{}_kn", 1e-3), ("dte", "dte_h1_{}_um", 1e6)):
                x = arrays[f"{ch}.pinion-gear.{half}"][win]
                fit = sig.fit_gear_lines(t[win], x, fm, shafts, n_harmonics=4, n_sidebands=1, n_shaft_harmonics=1)
                row[key.format(half)] = fit.amplitude_of("1xGMF") * scale
        acc = {}
        for k in arrays:
            if k.startswith("housing_acc."):
                fit = sig.fit_gear_lines(t[win], arrays[k][win], fm, shafts, n_harmonics=4, n_sidebands=1,
                                         n_shaft_harmonics=1)
                sensor = k[len("housing_acc."):].rsplit(".", 1)[0]
                acc[sensor] = acc.get(sensor, 0.0) + fit.amplitude_of("1xGMF") ** 2
        if acc:
            row["housing_ms2"] = math.sqrt(max(acc.values()))
        row["mean_force_L_kn"] = float(arrays["mesh_force.pinion-gear.L"][win].mean()) * 1e-3
        rows.append(row)
    return sorted(rows, key=lambda r: (-r["speed_rpm"], r["tip_relief_um"]))


def _fmt(rows):
    keys = list(rows[0])
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        out.append("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()) + " |")
    return "\n".join(out)


if __name__ == "__main__":
    print(_fmt(static_table()))
    if len(sys.argv) > 1:
        print()
        print(_fmt(dynamic_table(Path(sys.argv[1]))))
