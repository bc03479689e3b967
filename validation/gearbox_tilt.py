"""Axis tilt of one gear half (seed 002 §4.1: 0.03°, one half): L/R mesh-force fluctuation at the output
shaft frequency and its L/R phase, on the coarse-shaft seed model (rigid housing, 600 rpm, 560 kN·m).

The tilt is a lean of the left gear half's axis that turns with the gear (``tilt_rotating=True``), so the
gap it causes varies at the output shaft frequency f2 = 600/60 · 25/32 = 7.8125 Hz. Printed: amplitude
and phase at f2 of the normal force of each half and of its x/y components, the L/R phase difference,
the axial shuttle of the gear at f2, and the GMF amplitude and its ±f2 sidebands.

Usage::

    PYTHONPATH=. python validation/gearbox_tilt.py [--t-end 1.0] [--tilt-deg 0.03] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.io import save_json_atomic
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.catalog.scenarios import baseline


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--tilt-deg", type=float, default=0.03)
    ap.add_argument("--level", default="coarse")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    gb = baseline.gearbox(a.level)
    dev = HalfDeviation(gear="gear", half="L", tilt_in_plane=math.radians(a.tilt_deg), tilt_rotating=True)
    out = {}
    for name, devs in (("perfect", {}), ("tilt", {"pinion-gear": (dev,)})):
        sc = baseline.scenario("full").with_(t_end=a.t_end, steady_start=0.3, deviations=devs,
                                             solver=SolverSettings())
        res = Simulation(gb, sc, quiet=True).run()
        f2 = res.metadata["mesh_frequency_hz"] / 32.0
        fm = res.metadata["mesh_frequency_hz"]
        t = res.time
        row = dict(status=res.status, f_shaft2_hz=f2)
        for h in "LR":
            for ch in ("mesh_force", "mesh_force_x", "mesh_force_y"):
                c = line_component(t, res[f"{ch}.pinion-gear.{h}"], f2, 0.3)
                row[f"{ch}.{h}"] = dict(amp=float(abs(c)), phase_deg=float(np.degrees(np.angle(c))))
            row[f"mean_force.{h}"] = res.mean(f"mesh_force.pinion-gear.{h}", 0.3)
            row[f"gmf.{h}"] = float(abs(line_component(t, res[f"mesh_force.pinion-gear.{h}"], fm, 0.3)))
            row[f"gmf-f2.{h}"] = float(abs(line_component(t, res[f"mesh_force.pinion-gear.{h}"], fm - f2, 0.3)))
            row[f"gmf+f2.{h}"] = float(abs(line_component(t, res[f"mesh_force.pinion-gear.{h}"], fm + f2, 0.3)))
        for ch in ("mesh_force", "mesh_force_x", "mesh_force_y"):
            row[f"{ch}.phase_R_minus_L_deg"] = float(((row[f"{ch}.R"]["phase_deg"] - row[f"{ch}.L"]["phase_deg"]
                                                      + 180) % 360) - 180)
        c = line_component(t, res["centre.gear.L.z"], f2, 0.3)
        row["axial_shuttle_gear_amp_m"] = float(abs(c))
        Fb = sum(line_component(t, res[f"bearing_force.{b}.y"], f2, 0.3) for b in ("output-a", "output-b"))
        row["output_bearings_sum_y_f2_amp"] = float(abs(Fb))
        out[name] = row
        print(name, json.dumps(row, indent=1), flush=True)
    if a.json:
        save_json_atomic(a.json, out)


if __name__ == "__main__":
    main()
