"""Rigid limit: Exudyn gearbox with very stiff, light shafts and very stiff bearings vs the independent
lumped torsional pair fed the same slice stiffness functions (DTE and mesh force at the GMF, 2 %)."""

import pytest

from gearbox_mbs.post.signal import line_component
from gearbox_mbs.workflows.validation import rigid_limit_runs


def test_rigid_limit_matches_lumped_pair():
    res, ref, model = rigid_limit_runs()      # the same pair of runs `gearbox-mbs validate --full` reports
    t0 = 0.06
    dte = 0.5 * (res["dte.pinion-gear.L"] + res["dte.pinion-gear.R"])
    F = res["mesh_force.pinion-gear.L"] + res["mesh_force.pinion-gear.R"]
    fm = model.mesh_frequency
    a_dte, a_dte_ref = abs(line_component(res.time, dte, fm, t0)), abs(line_component(ref["time"], ref["dte"], fm, t0))
    a_F, a_F_ref = abs(line_component(res.time, F, fm, t0)), abs(line_component(ref["time"], ref["force"].sum(1), fm, t0))
    assert a_dte_ref > 1e-6 and a_F_ref > 1e3          # a real fluctuation, not noise
    assert a_dte == pytest.approx(a_dte_ref, rel=0.02)
    assert a_F == pytest.approx(a_F_ref, rel=0.02)
    assert dte[res.time >= t0].mean() == pytest.approx(ref["dte"][ref["time"] >= t0].mean(), rel=0.01)
