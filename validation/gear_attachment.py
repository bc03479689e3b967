"""GMF force per half of the seed 002/003 gearbox (perfect gears) against the gear attachment and the central
shaft-segment diameters (validation/gear_attachment.md).

Usage::

    python validation/gear_attachment.py [--formulation linear|nonlinear] [--level full|coarse] [--t-end S]
        [--cases NAME,...]
"""

from __future__ import annotations

import argparse
import json
import time

import gearbox_mbs.mbs.builder as builder
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.inputs.train import ShaftSegment
from gearbox_mbs.post import signal as sig
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.workflows.study import case_metrics

#: central segment diameters of the issue's variant [m]: the pinion root diameter and a gear body of 0.80 m
CENTRAL = {"input": 0.633, "output": 0.80}


def variant(train, attachment="node", hub=False, central=False, contact_point="pitch"):
    """The seed train with gear ``attachment``, optional hubs (pinion root diameter, gear body 0.80 m) or
    central shaft segments of those diameters, and the mesh's ``contact_point``."""
    train = train.replace_item("meshes", "pinion-gear", contact_point=contact_point)
    for g in ("pinion", "gear"):
        sh = train.gear(g).shaft
        train = train.replace_item("gears", g, attachment=attachment, hub_diameter=CENTRAL[sh] if hub else None)
    if central:
        for sh in ("input", "output"):
            segs = tuple(ShaftSegment(s.z_start, s.z_end, CENTRAL[sh], s.inner_diameter)
                         if abs(s.z_start + 0.45) < 1e-9 else s for s in train.shaft(sh).segments)
            train = train.replace_item("shafts", sh, segments=segs)
    return train


CASES = {
    "node": dict(),
    "face": dict(attachment="face"),
    "node+central": dict(central=True),
    "face+central": dict(attachment="face", central=True),
    "node+hub": dict(hub=True),
    "face+hub": dict(attachment="face", hub=True),
    "node+load": dict(contact_point="load"),
    "face+load": dict(attachment="face", contact_point="load"),
    "face+hub+load": dict(attachment="face", hub=True, contact_point="load"),
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--formulation", default="linear")
    ap.add_argument("--level", default="full")
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--tie-factor", type=float, default=None, help="override FACE_TIE_FACTOR [-]")
    a = ap.parse_args()
    if a.tie_factor is not None:
        builder.FACE_TIE_FACTOR = a.tie_factor
    sc = baseline.scenario("full").with_(t_end=a.t_end)
    for name in a.cases.split(","):
        train = variant(baseline.gearbox(a.level), **CASES[name])
        t0 = time.time()
        res = Simulation(train, sc, formulation=a.formulation).run()
        m = case_metrics(res)
        gmf, ts = float(res.metadata["mesh_frequency_hz"]), float(res.metadata["steady_start"])
        extra = {}
        for h in "LR":
            for ch in ("friction_force", "contact_force"):
                x = res[f"{ch}.pinion-gear.{h}"]
                extra[f"{ch}_gmf_{h}_n"] = round(abs(sig.line_component(res.time, x, gmf, ts)), 1)
                extra[f"{ch}_mean_{h}_n"] = round(float(x[res.time >= ts].mean()), 1)
        row = dict(case=name, formulation=a.formulation, level=a.level, tie_factor=builder.FACE_TIE_FACTOR,
                   status=res.metadata["status"], wall_s=round(time.time() - t0, 1),
                   **{k: round(m[k], 1) for k in ("gmf_L_n", "gmf_R_n", "mean_L_n", "mean_R_n")}, **extra)
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
