"""GMF line of the tilting moment on the output-gear halves about their centres [N·m], pitch point against the load-weighted contact position (linear formulation, seed fidelity; validation/gear_attachment.md).

Usage: python validation/gear_attachment_tilt.py
"""
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from gear_attachment import variant  # noqa: E402
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.simulation import Simulation
from gearbox_mbs.mbs.linear_model import integrate_linear
from gearbox_mbs.post import signal as sig
sc = baseline.scenario("full")
for cp in ("pitch", "load"):
    sim = Simulation(variant(baseline.gearbox("full"), contact_point=cp), sc, quiet=True)
    model = sim.build()
    raw = integrate_linear(model, sim.solver, sc.t_end, quiet=True)
    t = raw["time"]; co = raw["coordinates"]
    m = t >= sc.steady_start
    row = {"contact_point": cp}
    for hm in model.half_meshes:
        w1, wt1 = co[hm.node1]; w2, wt2 = co[hm.node2]
        W, Wt = np.hstack([w1, w2]), np.hstack([wt1, wt2])
        law = hm.law
        law.compiled = False
        Q = np.array([law.force_small(tt, W[i], Wt[i]) for i, tt in enumerate(t)])
        for k, ax in enumerate("xy"):          # Q_w[9:11]: tilting moment on the gear half about its centre
            x = Q[:, 9 + k]
            row[f"{hm.half}.M{ax}_mean_Nm"] = round(float(x[m].mean()), 1)
            row[f"{hm.half}.M{ax}_gmf_Nm"] = round(abs(sig.line_component(t, x, model.mesh_frequency, sc.steady_start)), 1)
    print(json.dumps(row), flush=True)
