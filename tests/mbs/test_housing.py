"""The fixed-base linear housing superelement (default) against the full FE model, the reduced model and
Exudyn's FFRF body; and in the gearbox against the rigid housing."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from gearbox_mbs.fem import housing as fh
from gearbox_mbs.post.signal import line_component
from helpers import housing_system as _system


@pytest.fixture(scope="module")
def coarse_mesh():
    return fh.load_tet_mesh("coarse")


@pytest.fixture(scope="module")
def coarse():
    """The coarse housing, 30 modes (the reduction cache; its correctness is tests/fem/test_housing.py's).

    tet4 on purpose: these tests check the superelement plumbing against the same reduced model, not the
    housing's physics, and the tet4 reduction costs ≈ 3 s against 30–40 s for the gearbox's default tet10
    on an empty cache (validation/housing.md)."""
    return fh.load_housing("coarse", n_modes=30, element="tet4")


@pytest.fixture(scope="module")
def full_fe(coarse, coarse_mesh):
    """Full FE stiffness with the same boundary conditions (base clamped, seats RBE2 about their centres)."""
    from gearbox_mbs.fem.tet_fe import stiffness_mass
    K, _ = stiffness_mass(coarse_mesh.points, coarse_mesh.tets)
    T, idx = fh.rbe2_transformation(coarse_mesh, centres=coarse.interface_centres)
    return (T.T @ K @ T).tocsc(), idx


def _settings():
    import exudyn as exu
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.staticSolver.verboseMode = 0
    ss.timeIntegration.verboseMode = 0
    return ss


def test_linear_is_the_default_and_bad_formulation_is_refused(coarse):
    sc, mbs, h = _system(coarse)
    assert h.formulation == "linear" and set(h.seat_nodes) == set(coarse.seat_names)
    assert set(h.seat_markers) == set(h.seat_rigid_markers) == set(coarse.seat_names)
    with pytest.raises(ValueError, match="formulation"):
        _system(coarse, formulation="modal")
    with pytest.raises(ValueError, match="stiffness_damping"):
        _system(coarse, stiffness_damping=-1.0)


@pytest.mark.parametrize("load", ["force", "torque"])
def test_static_seat_load_matches_full_fe(coarse, full_fe, load):
    """Force or torque on a seat; the seat node's coordinates are the seat-centre displacement and rotation.

    Reference: the full FE model with the same RBE2 seats, (Tᵀ K T)⁻¹ f. Craig–Bampton is exact for
    interface loads, so the tolerance is solver round-off (1e-6 relative). The torque case checks the
    sign convention of the rotation coordinates (exudyn.FEM's RBE2 modes use r = −θ).
    """
    import exudyn as exu
    import exudyn.itemInterface as eii
    import scipy.sparse.linalg as sla

    seat = "seat-output-b"
    V = np.array([1.0e5, -2.0e5, 3.0e4]) if load == "force" else np.array([2.0e4, 5.0e4, -3.0e4])  # N or N·m
    sc, mbs, h = _system(coarse)
    if load == "force":
        mbs.AddLoad(eii.LoadForceVector(markerNumber=h.seat_markers[seat], loadVector=V.tolist()))
    else:
        mbs.AddLoad(eii.LoadTorqueVector(markerNumber=h.seat_rigid_markers[seat], loadVector=V.tolist()))
    mbs.Assemble()
    exu.SolveStatic(mbs, _settings())
    q_mbs = np.asarray(mbs.GetNodeOutput(h.seat_nodes[seat], exu.OutputVariableType.Coordinates))

    Kc, idx = full_fe
    f = np.zeros(Kc.shape[0])
    s0 = idx[seat].start + (0 if load == "force" else 3)
    f[s0:s0 + 3] = V
    q_fe = sla.spsolve(Kc, f)[idx[seat]]          # (u_c [m], θ [rad]) of the seat
    # solver round-off 1e-6 relative; a torque acts through the Tait–Bryan angles (G(θ) = I + O(θ)), a
    # geometric nonlinearity of relative size O(|θ|) ≈ 3e-5 here that the linear FE model does not have
    rel = 1e-6 + (2 * np.abs(q_fe[3:]).max() if load == "torque" else 0.0)
    np.testing.assert_allclose(q_mbs[:3], q_fe[:3], rtol=0, atol=rel * np.abs(q_fe[:3]).max())
    np.testing.assert_allclose(q_mbs[3:], q_fe[3:], rtol=0, atol=rel * np.abs(q_fe[3:]).max())
    assert np.abs(q_fe[:3]).max() > 1e-7 and np.abs(q_fe[3:]).max() > 1e-9    # a real deflection / rotation


def test_assembled_eigenfrequencies_equal_reduced_model(coarse):
    """The superelement alone (base clamped by construction): Exudyn's eigenvalues = eig(K_r, M_r) (1e-6)."""
    sc, mbs, h = _system(coarse, stiffness_damping=0.0)
    mbs.Assemble()
    f, _ = mbs.ComputeODE2Eigenvalues(convert2Frequencies=True, useSparseSolver=False)
    f = np.sort(np.asarray(f))
    assert len(f) == coarse.mode_basis.shape[1]               # no extra (massless or rigid) coordinates
    np.testing.assert_allclose(f[:20], coarse.f_reduced_hz[:20], rtol=1e-6)


def _harmonic_run(coarse, formulation, seat, f0, F0, beta):
    import exudyn as exu
    import exudyn.itemInterface as eii

    w = 2 * np.pi * f0
    sc, mbs, h = _system(coarse, stiffness_damping=beta, formulation=formulation)
    mbs.AddLoad(eii.LoadForceVector(markerNumber=h.seat_markers[seat], loadVector=[0, 0, 0],
                                    loadVectorUserFunction=lambda mbs, t, load: [0, F0 * np.sin(w * t), 0]))
    h.add_acceleration_sensor("top", seat)
    h.add_acceleration_sensor("corner", (0.4, 10.0, 0.0))
    h.add_modal_sensor()
    mbs.Assemble()
    ss = _settings()
    ss.timeIntegration.endTime = 0.06
    ss.timeIntegration.numberOfSteps = 600
    ss.timeIntegration.generalizedAlpha.spectralRadius = 0.9
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return h, h.channels(), h.modal_history()


@pytest.fixture(scope="module")
def harmonic(coarse):
    """150 Hz, 0.1 MN vertical force on a seat, β = 1e-4 s (ζ ≈ 9 % at 300 Hz), both formulations."""
    args = ("seat-input-fixed", 150.0, 1.0e5, 1.0e-4)
    return args, {f: _harmonic_run(coarse, f, *args) for f in ("linear", "ffrf")}


def test_harmonic_seat_load_acceleration_matches_frequency_domain(coarse, harmonic):
    (seat, f0, F0, beta), runs = harmonic
    h, ch, _ = runs["linear"]
    assert set(ch) == {"time"} | {f"housing_acc.{s}.{a}" for s in ("top", "corner") for a in "xyz"}
    w = 2 * np.pi * f0
    # reference: Mr q'' + β Kr q' + Kr q = Q sin ωt with Q the seat-centre translation (RBE2 seat)
    Psi = coarse.mode_basis.reshape(coarse.n_nodes, 3, -1)
    k = 6 * coarse.seat_names.index(seat) + 1
    Q = np.zeros(coarse.mode_basis.shape[1])
    Q[k] = F0
    X = np.linalg.solve(coarse.stiffness_reduced * (1 + 1j * w * beta) - w ** 2 * coarse.mass_reduced, Q)
    t = ch["time"]
    last = t >= t[-1] - 1 / f0                       # last forcing period: transients decayed (e^-10)
    for name in ("top", "corner"):
        node = h.sensors[name][1]
        amp = np.abs(Psi[node] @ X).max() * w ** 2
        for j, ax in enumerate("xyz"):
            a_ref = np.imag(-w ** 2 * (Psi[node, j, :] @ X) * np.exp(1j * w * t[last]))
            # 2 % of the amplitude: generalized-α at 67 steps per period + the decayed start transient
            assert np.max(np.abs(ch[f"housing_acc.{name}.{ax}"][last] - a_ref)) < 0.02 * amp, (name, ax)
        assert amp > 0.1                             # m/s²: the check is not on a zero signal


def test_linear_superelement_equals_ffrf_body(harmonic):
    """Same equations for a fixed base: channels and Craig–Bampton coordinates agree to 1e-6 of their size."""
    _, runs = harmonic
    (_, ch_l, (t_l, q_l)), (_, ch_f, (t_f, q_f)) = runs["linear"], runs["ffrf"]
    np.testing.assert_allclose(t_l, t_f)
    for k, v in ch_f.items():
        np.testing.assert_allclose(ch_l[k], v, atol=1e-6 * np.abs(v).max(), err_msg=k)
    np.testing.assert_allclose(q_l, q_f, atol=1e-6 * np.abs(q_f).max())


# --- in the gearbox ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def gearbox_runs(coarse):
    """The test-level seed 002 gearbox (8/8 elements, 6 slices, 0.06 s): rigid, coarse, and a 100× stiffer
    coarse housing (housing modes × 10, ≈ 3 kHz)."""
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import baseline

    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    stiff = dataclasses.replace(coarse, stiffness_reduced=100.0 * coarse.stiffness_reduced)
    return sc, {name: Simulation(gb, sc, housing=hs, quiet=True).run()
                for name, hs in (("rigid", "rigid"), ("coarse", coarse), ("stiff", stiff))}


@pytest.mark.slow      # ≈ 4 s (three gearbox runs): outside the default suite's budget, run in CI's selection
def test_gearbox_housing_keeps_mean_bearing_forces(gearbox_runs):
    """Each shaft sits on two bearings (statically determinate radially; axial: one fixed bearing), so the
    housing compliance cannot change the mean bearing loads: within 1 % of the bearing's radial load
    (the margin is the residual start transient of the lightly damped housing in the 20 ms window)."""
    sc, runs = gearbox_runs
    r, c = runs["rigid"], runs["coarse"]
    assert r.status == c.status == "ok"
    ts = sc.steady_window_start
    names = sorted({k.rsplit(".", 1)[0] for k in r.channels if k.startswith("bearing_force.")})
    assert len(names) == 4
    for b in names:
        ref = np.array([r.mean(f"{b}.{a}", ts) for a in "xyz"])
        got = np.array([c.mean(f"{b}.{a}", ts) for a in "xyz"])
        assert np.linalg.norm(ref[:2]) > 1e5          # N: loaded bearings
        assert np.all(np.abs(got - ref) < 0.01 * np.linalg.norm(ref[:2])), b
    hc = [k for k in c.channels if k.startswith("housing_acc.")]
    assert len(hc) == 12 and all(np.all(np.isfinite(c[k])) for k in hc)     # 4 seat sensors × xyz


@pytest.mark.slow      # ≈ 4 s (the three gearbox runs): run in CI's selection
def test_gearbox_gmf_response_rigid_limit_and_transmission_error(gearbox_runs):
    """GMF (250 Hz) response.

    - A 100× stiffer housing (modes ≈ 3 kHz, seat compliance ≈ 0.1 % of the bearings') must give the
      rigid-housing GMF mesh force within 1 %.
    - With the real coarse housing the mesh *force* at GMF legitimately differs (its first mode, 299 Hz,
      is close to the 250 Hz GMF: +1 % on the L half, ≈ +18 % on the R half, see validation/housing.md),
      but the GMF transmission error is set by the mesh stiffness variation (quasi-static, the mesh mode
      is far above 250 Hz) and stays within 3 % of the rigid-housing value.
    """
    sc, runs = gearbox_runs
    ts, fm = sc.steady_window_start, runs["rigid"].metadata["mesh_frequency_hz"]

    def gmf(res, q):
        return abs(line_component(res.time, res[f"{q}.pinion-gear.L"] + res[f"{q}.pinion-gear.R"], fm, ts))

    F_r, F_s = gmf(runs["rigid"], "mesh_force"), gmf(runs["stiff"], "mesh_force")
    assert F_r > 1e3                                   # N: a real GMF force
    assert abs(F_s / F_r - 1) < 0.01
    for half in "LR":
        a, b = (abs(line_component(runs[k].time, runs[k][f"mesh_force.pinion-gear.{half}"], fm, ts)) for k in ("rigid", "stiff"))
        assert abs(b / a - 1) < 0.01, half
    D_r, D_c = gmf(runs["rigid"], "dte"), gmf(runs["coarse"], "dte")
    assert D_r > 1e-6                                  # m: a real transmission error
    assert abs(D_c / D_r - 1) < 0.03


@pytest.mark.slow
def test_gearbox_linear_equals_ffrf(coarse):
    """Whole test gearbox, 0.02 s: the FFRF housing gives the same bearing forces and housing channels (Newton
    tolerance 1e-8 for both: the two formulations agree to the iteration's tolerance, not beyond)."""
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import baseline

    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    sc = sc.with_(solver=sc.solver.with_(newton_rtol=1e-8))
    lin = Simulation(gb, sc, housing=coarse, quiet=True, t_end=0.02, formulation="nonlinear").run()
    ffrf = Simulation(gb, sc, housing=coarse, quiet=True, t_end=0.02, housing_formulation="ffrf",
                      formulation="nonlinear").run()
    assert ffrf.metadata["housing_formulation"] == "ffrf" and lin.metadata["housing_formulation"] == "linear"
    for k in ffrf.channels:
        if k.startswith(("bearing_force.", "housing_acc.", "mesh_force.")):
            v = ffrf[k]
            np.testing.assert_allclose(lin[k], v, atol=1e-6 * max(np.abs(v).max(), 1.0), err_msg=k)


def test_modal_damping_free_decay_gives_the_set_ratio_per_mode(coarse):
    """Free response of the superelement alone with ζ = 1 % on mode 1 and 3 % on every higher mode: started
    with a velocity in modes 1 and 2, each mode's coordinate decays as exp(−ζωt) (the analytic free response
    of a viscously damped mode; independent of the code); the fitted ζ is within 3 % of the set one, and no
    energy leaks into mode 3. Trapezoidal rule (spectral radius 1: no numerical damping), 100 steps per period
    of mode 2."""
    import exudyn as exu
    from gearbox_mbs.mbs import housing as mh

    damped = mh.with_damping(coarse, [0.01, 0.03])
    assert mh.damping_ratio(damped) == [0.01, 0.03] and mh.damping_ratio(coarse) == mh.HOUSING_DAMPING_RATIO
    with pytest.raises(ValueError, match="housing_damping_ratio"):
        mh.with_damping(coarse, 1.5)
    M, K, _ = mh.seat_coordinate_matrices(damped)
    w2, phi = scipy.linalg.eigh(K, M)
    omega = np.sqrt(w2)
    v0 = 0.01 * phi[:, 0] + 0.01 * phi[:, 1]            # [m/s] per unit modal velocity
    sc, mbs, h = _system(damped)
    n_seat = len(coarse.seat_names)
    for k, s in enumerate(coarse.seat_names):
        mbs.SetNodeParameter(h.seat_nodes[s], "initialVelocities", v0[6 * k:6 * k + 6].tolist())
    mbs.SetNodeParameter(h.modal_node, "initialCoordinates_t", v0[6 * n_seat:].tolist())
    h.add_modal_sensor()
    mbs.Assemble()
    ss = _settings()
    period2 = 2 * np.pi / omega[1]
    ss.timeIntegration.endTime = 12 * 2 * np.pi / omega[0]
    ss.timeIntegration.numberOfSteps = int(round(ss.timeIntegration.endTime / period2 * 100))
    ss.solution.sensors.writePeriod = 0.999 * ss.timeIntegration.endTime / ss.timeIntegration.numberOfSteps
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.TrapezoidalIndex2)
    t, q_cb = h.modal_history()
    q = q_cb * mh.interface_sign(coarse)[None, :]           # physical seat coordinates
    eta = q @ (M @ phi[:, :3])                               # modal coordinates (ΦᵀMΦ = I)
    for i, zeta in ((0, 0.01), (1, 0.03)):
        y = eta[:, i]
        pk = np.flatnonzero((np.abs(y[1:-1]) > np.abs(y[:-2])) & (np.abs(y[1:-1]) >= np.abs(y[2:]))) + 1
        rate = -np.polyfit(t[pk], np.log(np.abs(y[pk])), 1)[0]       # ζω [1/s]
        assert len(pk) > 10
        assert rate / omega[i] == pytest.approx(zeta, rel=0.03)
    assert np.abs(eta[:, 2]).max() < 1e-6 * np.abs(eta[:, 0]).max()
