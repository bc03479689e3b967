"""The housing's finite element in the gearbox: predictions use quadratic tets (tet10) by default.

Linear tets lock in the housing's 50 mm walls (first base-clamped mode of the coarse mesh 298.5 Hz with tet4,
145.6 Hz with tet10, 138.7 Hz for the 61k-node tet10 mesh; validation/housing.md), so `Simulation`, `run`,
`study` and the sweep adapter take tet10 unless told otherwise; tests that only check plumbing pass tet4.
"""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.fem import housing as fh


def _test_gearbox():
    from gearbox_mbs.catalog.scenarios import baseline
    return baseline.gearbox("test"), baseline.scenario("test")


def test_prediction_default_is_tet10_and_explicit_choice_is_kept():
    """No reduction and no run here: which element each entry point asks `load_housing` for."""
    from gearbox_mbs.cli import run as cli_run, study as cli_study
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.workflows.study import StudySettings

    gb, sc = _test_gearbox()
    for level in fh.LEVELS:
        assert fh.default_element(level) == "tet10"
        assert Simulation(gb, sc, housing=level).housing_element == "tet10"
        assert Simulation(gb, sc, housing=level, housing_element="tet4").housing_element == "tet4"
        assert StudySettings(housing=level).housing_element == "tet10"
    assert Simulation(gb, sc, housing="rigid").housing_element is None
    assert StudySettings().housing_element == "tet10"            # the main study (README's first command)
    assert StudySettings(housing="rigid", housing_element="tet4").housing_element is None
    # the two settings are different set-ups: a study folder of one is not resumed with the other
    assert StudySettings(housing_element="tet4").describe() != StudySettings().describe()
    for mod in (cli_run, cli_study):
        p = argparse.ArgumentParser()
        mod.add_arguments(p)
        argv = ["x.py"] if mod is cli_run else []
        assert p.parse_args(argv).housing_element is None        # → the level's default (tet10)
        assert p.parse_args(argv + ["--housing-element", "tet4"]).housing_element == "tet4"
        with pytest.raises(SystemExit):
            p.parse_args(argv + ["--housing-element", "tet8"])
    with pytest.raises(ValueError, match="housing_element"):
        Simulation(gb, sc, housing="coarse", housing_element="hex8")
    with pytest.raises(ParameterError, match="housing_element"):
        StudySettings(housing_element="hex8")


@pytest.mark.slow   # the first tet10 reduction of the coarse mesh takes 30–40 s with an empty cache
def test_gearbox_default_housing_has_the_tet10_frequencies():
    """The gearbox built with the default coarse housing (level 'test' gearbox, no run).

    1. Bearings made stiffness-free and every shaft coordinate constrained: the remaining system is the
       housing with free seats, so Exudyn's lowest eigenfrequency of the *assembled gearbox* must be the
       tet10 model's first base-clamped mode, 145.63 Hz from the full FE eigen-solution of the same mesh
       (validation/housing.md; Craig–Bampton error of mode 1 ≈ 0.001 %, tolerance 0.1 % = the reduction's
       error bound for the first modes). The tet4 housing would give 298.6 Hz.
    2. Bearings restored (shafts still constrained): the seats hang on the bearing springs. Exudyn's
       frequencies must equal eig(Dᵀ K_r D + K_b, Dᵀ M_r D) assembled here in numpy from the reduced matrices
       and the bearings' radial/axial stiffnesses on the seat translations (1e-6: the same linear model).
    """
    import exudyn as exu

    from gearbox_mbs.mbs.housing import interface_sign
    from gearbox_mbs.simulation import Simulation

    gb, sc = _test_gearbox()
    sim = Simulation(gb, sc, housing="coarse", quiet=True, formulation="nonlinear")   # inspects the Exudyn items
    assert sim.housing_element == "tet10"
    model = sim.build()
    mbs, hs = model.mbs, model.housing
    red = hs.housing
    assert red.settings["element"] == "tet10" and red.points.shape[0] > 10_000     # quadratic: 11,001 nodes
    mbs.Assemble()
    housing_nodes = [hs.seat_nodes[s] for s in red.seat_names] + [hs.modal_node]
    free = set()
    for n in housing_nodes:
        i0 = mbs.GetNodeODE2Index(n)
        free.update(range(i0, i0 + len(mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates))))
    n_ode2 = len(mbs.systemData.GetODE2Coordinates())
    constrained = [i for i in range(n_ode2) if i not in free]
    assert len(free) == red.mode_basis.shape[1] == 54

    def frequencies(k=6):
        f, _ = mbs.ComputeODE2Eigenvalues(constrainedCoordinates=constrained, convert2Frequencies=True,
                                          useSparseSolver=False, ignoreAlgebraicEquations=True)
        return np.sort(np.asarray(f))[:k]

    stiff = {}
    for name, obj in model.bearing_objects.items():
        stiff[name] = list(mbs.GetObjectParameter(obj, "stiffness"))
        mbs.SetObjectParameter(obj, "stiffness", [0.0, 0.0, 0.0])
    f_free = frequencies()
    assert abs(f_free[0] - 145.63) < 1e-3 * 145.63                    # Hz, see docstring
    np.testing.assert_allclose(f_free, red.f_reduced_hz[:6], rtol=1e-6)

    for name, obj in model.bearing_objects.items():
        mbs.SetObjectParameter(obj, "stiffness", stiff[name])
    f_bear = frequencies()
    D = interface_sign(red)
    K = D[:, None] * red.stiffness_reduced * D[None, :]
    M = D[:, None] * red.mass_reduced * D[None, :]
    seat_index = {s: k for k, s in enumerate(red.seat_names)}
    for b in gb.bearings:
        i0 = 6 * seat_index[b.seat]
        K[i0:i0 + 3, i0:i0 + 3] += np.diag(stiff[b.name])
    from scipy.linalg import eigh
    f_ref = np.sqrt(eigh(K, M, eigvals_only=True)[:6]) / (2 * np.pi)
    # the bearings (3e9 N/m) really act on the seats: a shift far above the 1e-6 tolerance
    assert np.max(f_ref / f_free - 1) > 1e-3
    np.testing.assert_allclose(f_bear, f_ref, rtol=1e-6)


@pytest.mark.parametrize("command", [["run", "baseline", "--level", "test", "--t-end", "0.01"],
                                     ["study", "--level", "test", "--cases", "perfect"]])
def test_cli_housing_element_with_the_rigid_housing_is_one_error(command, capsys, tmp_path, monkeypatch):
    # `--housing rigid --housing-element tet4` ran and ignored the element (the metadata said null)
    from gearbox_mbs.cli import main
    monkeypatch.chdir(tmp_path)                          # a bundled scenario: any folder
    out = tmp_path / ("r.npz" if command[0] == "run" else "study")
    code = main([*command, "--housing", "rigid", "--housing-element", "tet4", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"gearbox-mbs {command[0]}: error: --housing-element = 'tet4' is invalid with --housing rigid" in err
    assert not out.exists()
