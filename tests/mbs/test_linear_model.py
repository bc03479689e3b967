"""The linear-rotordynamic formulation against the nonlinear one (gearbox_mbs.mbs.linear_model).

The two formulations share parameters, node placement and the mesh force law, but not their kinematics:
geometrically exact spinning beams on Euler-parameter nodes (Exudyn) against linear FE rotors about the
nominal spin (numpy matrices, condensed) — an independent check of each other at small tilts. Sizes are the
test level (8/8 shaft elements, 6 slices per half, 0.06 s); the seed-size comparison is in
validation/linear_formulation.md.
"""

import numpy as np
import pytest

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.mbs.linear_model import LinearForces, assemble_linear_model
from gearbox_mbs.simulation import Simulation

PAIR = "pinion-gear"


@pytest.fixture(scope="module")
def runs():
    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    out = {f: Simulation(gb, sc, housing="rigid", quiet=True, formulation=f).run() for f in ("linear", "nonlinear")}
    out["full-FE"] = Simulation(gb, sc, housing="rigid", quiet=True, formulation="linear")
    out["full-FE"].model = assemble_linear_model(gb, sc, compiled=sc.solver.compiled, cutoff_hz=None)
    out["full-FE"] = out["full-FE"].run()
    return out, sc


def _window(res, sc):
    return res.time >= sc.steady_window_start


@pytest.mark.slow      # ≈ 11 s under load: outside the default suite's budget, run in CI's selection
def test_same_channels_and_metadata(runs):
    out, _ = runs
    lin, nl = out["linear"], out["nonlinear"]
    assert lin.status == nl.status == "ok"
    assert set(lin.channels) == set(nl.channels)
    assert lin.metadata["formulation"] == "linear" and nl.metadata["formulation"] == "nonlinear"
    assert np.array_equal(lin.time, nl.time)


@pytest.mark.parametrize("channel", [f"mesh_force.{PAIR}.L", f"mesh_force.{PAIR}.R", f"dte.{PAIR}.L",
                                     "bearing_force.input-fixed.x", "bearing_force.input-fixed.y",
                                     "bearing_force.output-a.y", "torque.input"])
@pytest.mark.slow      # ≈ 11 s under load: outside the default suite's budget, run in CI's selection
def test_linear_matches_nonlinear(runs, channel):
    out, sc = runs
    m = _window(out["linear"], sc)
    a, b = out["linear"][channel][m], out["nonlinear"][channel][m]
    # mean: ≤ 0.1 % (the required agreement); fluctuation (the dynamic part, here mostly GMF): ≤ 2 % in RMS
    assert abs(a.mean() - b.mean()) <= 1e-3 * abs(b.mean())
    assert abs(a.std() - b.std()) <= 0.02 * b.std()


@pytest.mark.slow      # ≈ 11 s under load: outside the default suite's budget, run in CI's selection
def test_condensation_matches_the_full_fe_system(runs):
    out, sc = runs
    m = _window(out["linear"], sc)
    for ch in (f"mesh_force.{PAIR}.L", "bearing_force.input-fixed.y", "centre.gear.R.z"):
        a, b = out["linear"][ch][m], out["full-FE"][ch][m]
        # modes to 10 kHz kept: the condensed response is the full one to ≤ 0.1 % of its fluctuation
        assert np.sqrt(np.mean((a - b) ** 2)) <= 1e-3 * max(b.std(), 1e-12 * abs(b.mean()))


def test_mesh_jacobian_matches_finite_differences():
    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    model = assemble_linear_model(gb, sc, compiled=False)
    for hm in model.half_meshes:
        hm.law.jacobian_assumes_contact = False         # the exact Jacobian (the Newton matrix may differ)
    forces = LinearForces(model)
    rng = np.random.default_rng(3)
    q = np.zeros(model.n_solved)
    idx = forces.meshes[0][1]
    q[idx] = rng.normal(scale=1e-6, size=idx.size)
    q[idx[5]] = 2e-4                               # pinion rotated into contact
    qt = np.zeros_like(q)
    qt[idx] = rng.normal(scale=1e-4, size=idx.size)
    t = 0.0123
    for (fq, fqt) in ((1.0, 0.0), (0.0, 1.0)):
        J = forces.jacobian(t, q, qt, fq, fqt).toarray()
        h = 1e-9
        for j in idx:
            e = np.zeros_like(q)
            e[j] = h
            if fq:
                num = -(forces.force(t, q + e, qt) - forces.force(t, q - e, qt)) / (2 * h)
            else:
                num = -(forces.force(t, q, qt + e) - forces.force(t, q, qt - e)) / (2 * h)
            scale = np.abs(J).max()
            assert np.abs(J[:, j] - num).max() <= 1e-5 * scale


@pytest.mark.slow      # compiles the numba kernels on a fresh machine (≈ 35 s)
def test_one_call_kernel_equals_the_per_mesh_laws():
    # the packed all-meshes kernel against the per-half-mesh numpy laws (same arithmetic, independent code
    # paths): tilt and crowning deviations on both halves exercise the gaps the kernel forms from their harmonics
    # in the spin angles
    from gearbox_mbs.catalog.scenarios import crowning_tilt

    gb, sc = crowning_tilt.gearbox("test"), crowning_tilt.scenario("test")
    model = assemble_linear_model(gb, sc, compiled=True)
    fast = LinearForces(model)
    assert fast._packed is not None and fast._packed["coef_gap"].any()      # the gaps from their harmonics
    for hm in model.half_meshes:
        hm.law.compiled = False
    slow = LinearForces(model)
    rng = np.random.default_rng(7)
    q = rng.normal(scale=2e-6, size=model.n_solved)
    qt = rng.normal(scale=1e-4, size=model.n_solved)
    for _, idx in slow.meshes:
        q[idx[5]] += 2e-4
    for t in (0.0, 0.0137, 0.05):
        f1, f2 = fast.force(t, q, qt), slow.force(t, q, qt)
        assert np.abs(f1 - f2).max() <= 1e-9 * np.abs(f2).max()
        J1, J2 = fast.jacobian(t, q, qt, 1.0, 0.3).toarray(), slow.jacobian(t, q, qt, 1.0, 0.3).toarray()
        assert np.abs(J1 - J2).max() <= 1e-9 * np.abs(J2).max()


@pytest.mark.slow      # compiles the numba kernels on a fresh machine (≈ 35 s)
def test_compiled_channels_equal_the_numpy_channels():
    # the post-processing kernel against the per-step numpy path, with deviations (gaps) on both halves
    from gearbox_mbs.catalog.scenarios import crowning_tilt

    gb, sc = crowning_tilt.gearbox("test"), crowning_tilt.scenario("test")
    model = assemble_linear_model(gb, sc, compiled=True)
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 0.02, 40)
    W = rng.normal(scale=2e-6, size=(40, 12))
    W[:, 5] += 2e-4
    Wt = rng.normal(scale=1e-4, size=(40, 12))
    for hm in model.half_meshes:
        fast = hm.law.channels_small(t, W, Wt)
        hm.law.compiled = False
        slow = hm.law.channels_small(t, W, Wt)
        for key in ("force", "force_vec", "dte", "contact_fraction", "slice_force"):
            assert np.allclose(fast[key], slow[key], rtol=1e-10, atol=1e-9 * np.abs(slow[key]).max()), key
        # friction: the kernel path reads the tabulated weights (2048 per cycle), the numpy path evaluates them
        assert np.abs(slow["friction"]).max() > 0
        for key in ("friction", "slice_friction", "contact_force"):
            assert np.allclose(fast[key], slow[key], rtol=0, atol=2e-3 * np.abs(slow[key]).max()), key


@pytest.mark.slow      # reduces the coarse housing (tet4) on a fresh machine
def test_damping_in_the_user_function_equals_exudyns_damping(monkeypatch):
    # the dense condensed damping applied as −C ẇ in the force function (with f_qt C in the Jacobian) against
    # the same matrix given to Exudyn: identical equations, so identical histories up to round-off
    from gearbox_mbs.mbs import linear_model as LM

    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    out = {}
    for fill in (2.0, 0.0):                     # never / always moved to the user function
        monkeypatch.setattr(LM, "DENSE_DAMPING_FILL", fill)
        out[fill] = Simulation(gb, sc, housing="coarse", housing_element="tet4", quiet=True).run()
    for ch in ("housing_acc.seat-input-fixed.y", "bearing_force.input-fixed.y", f"mesh_force.{PAIR}.L"):
        a, b = out[0.0][ch], out[2.0][ch]
        assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max(), ch
