"""Flexible housing: meshes, mesh errors, Craig–Bampton vs full FE, the FFRF body in Exudyn."""

import json

import meshio
import numpy as np
from helpers import housing_system as _system
import pytest
from scipy.sparse.linalg import eigsh

from gearbox_mbs.fem import housing as fh
from gearbox_mbs.fem.craig_bampton import available_solvers, reduce_housing
from gearbox_mbs.fem.mesh import SEAT_NAMES, MeshError, load_mesh, tet_volumes
from gearbox_mbs.fem.tet_fe import stiffness_mass

A_CENTRE = 0.79270                      # m_n (z1+z2) / (2 cos β) = 25 mm · 57 / (2 cos 26°)
SEAT_POS = {"seat-input-fixed": (0.0, -0.65), "seat-input-floating": (0.0, 0.65),
            "seat-output-a": (A_CENTRE, -0.65), "seat-output-b": (A_CENTRE, 0.65)}
SEAT_RADIUS = {"seat-input-fixed": 0.29, "seat-input-floating": 0.29, "seat-output-a": 0.31, "seat-output-b": 0.31}
SEAT_WIDTH = {"seat-input-fixed": 0.19, "seat-input-floating": 0.19, "seat-output-a": 0.20, "seat-output-b": 0.20}


@pytest.fixture(scope="module")
def coarse_mesh():
    return fh.load_tet_mesh("coarse")


@pytest.fixture(scope="module")
def coarse(coarse_mesh, tmp_path_factory):
    """The coarse housing reduced from scratch (own cache folder: no dependence on earlier runs)."""
    return reduce_housing(coarse_mesh, n_modes=30, cache_dir=tmp_path_factory.mktemp("cb"))


# --- meshes ------------------------------------------------------------------------------------------

def test_committed_coarse_mesh_matches_registry_and_gearbox_layout(coarse_mesh):
    reg = json.loads((fh.MESH_DIR / "registry.json").read_text())
    entry = next(e for e in reg["meshes"] if e["level"] == "coarse")
    assert entry["length_unit"] == "m" and entry["n_nodes"] == coarse_mesh.n_nodes <= 2000
    assert entry["n_tets"] == coarse_mesh.n_tets
    assert (fh.MESH_DIR / entry["file"]).stat().st_size < 1_000_000
    p = coarse_mesh.points
    for name in SEAT_NAMES:
        nodes = coarse_mesh.node_sets[name]
        xc, zc = SEAT_POS[name]
        r = np.hypot(p[nodes, 0] - xc, p[nodes, 1])
        # bore nodes lie on the bearing outer diameter (1 µm: node placement round-off)
        assert np.allclose(r, SEAT_RADIUS[name], atol=1e-6)
        # seat spans exactly the bearing width around z = ±0.65 m (1 µm)
        assert p[nodes, 2].min() == pytest.approx(zc - SEAT_WIDTH[name] / 2, abs=1e-6)
        assert p[nodes, 2].max() == pytest.approx(zc + SEAT_WIDTH[name] / 2, abs=1e-6)
    # the cavity clears both gears: no material inside the tip cylinders over the face width
    gear_zone = np.abs(p[:, 2]) <= 0.365
    assert np.all(np.hypot(p[gear_zone, 0], p[gear_zone, 1]) > 0.745 / 2)
    assert np.all(np.hypot(p[gear_zone, 0] - A_CENTRE, p[gear_zone, 1]) > 0.94 / 2)
    # the base is the lowest face of the housing
    assert np.allclose(p[coarse_mesh.node_sets["base"], 1], p[:, 1].min())


@pytest.mark.slow
def test_full_mesh_is_at_least_the_seed_size_and_reduces_within_one_percent(tmp_path):
    mesh = fh.load_tet_mesh("full")
    assert mesh.n_nodes >= 9351 and mesh.n_tets >= 29871      # seed 002: 9,351 nodes, 29,871 elements
    s = fh.summary("full", n_modes=30, cache_dir=tmp_path)
    f_full, f_red = np.array(s["f_full_hz"]), np.array(s["f_reduced_hz"])
    assert np.all(np.abs(f_red / f_full - 1) < 0.01) and np.all(f_red >= f_full * (1 - 1e-9))


def _cube(shift=0.0):
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float) + shift
    return x, np.array([[0, 1, 2, 3], [1, 2, 3, 4]])


def _write(tmp_path, name, points, cells, point_data=None):
    path = tmp_path / name
    meshio.Mesh(points, cells, point_data=point_data or {}).write(str(path))
    return path


def _sets(n, empty=()):
    d = {}
    for k, name in enumerate(("base", *SEAT_NAMES)):
        m = np.zeros(n, dtype=np.int32)
        if name not in empty:
            m[k % n] = 1
        d[name] = m
    return d


def test_good_user_mesh_with_point_data_sets_loads(tmp_path):
    x, t = _cube()
    t[1] = t[1][[0, 2, 1, 3]] if tet_volumes(x, t[1:])[0] < 0 else t[1]
    path = _write(tmp_path, "ok.vtu", x, [("tetra", t)], _sets(5))
    m = load_mesh(path)
    assert m.n_tets == 2 and all(len(m.node_sets[n]) == 1 for n in SEAT_NAMES)


def test_bad_meshes_give_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_mesh(tmp_path / "missing.msh")
    garbage = tmp_path / "garbage.msh"
    garbage.write_text("this is not a mesh\n")
    with pytest.raises(MeshError, match="cannot read"):
        load_mesh(garbage)
    x, t = _cube()
    ok = t.copy()
    ok[tet_volumes(x, ok) < 0] = ok[tet_volumes(x, ok) < 0][:, [0, 2, 1, 3]]
    tri = _write(tmp_path, "tri.vtu", x, [("triangle", np.array([[0, 1, 2]]))], _sets(5))
    with pytest.raises(MeshError, match="no tetrahedra"):
        load_mesh(tri)
    mixed = ok.copy()
    mixed[1] = mixed[1][[0, 2, 1, 3]]
    with pytest.raises(MeshError, match="inverted"):
        load_mesh(_write(tmp_path, "inv.vtu", x, [("tetra", mixed)], _sets(5)))
    x2, t2 = _cube(shift=5.0)
    two = np.vstack([ok, ok + 5])
    with pytest.raises(MeshError, match="disconnected"):
        load_mesh(_write(tmp_path, "two.vtu", np.vstack([x, x2]), [("tetra", two)], _sets(10)))
    with pytest.raises(MeshError, match="'seat-output-a' is empty"):
        load_mesh(_write(tmp_path, "empty.vtu", x, [("tetra", ok)], _sets(5, empty=("seat-output-a",))))
    with pytest.raises(MeshError, match="'seat-input-fixed' not found"):
        load_mesh(_write(tmp_path, "noset.vtu", x, [("tetra", ok)], {"base": np.ones(5, np.int32)}))
    with pytest.raises(MeshError, match="degenerate"):
        flat = x.copy()
        flat[3] = [0.5, 0.5, 0.0]
        load_mesh(_write(tmp_path, "flat.vtu", flat, [("tetra", ok[:1])], _sets(5)))


# --- FE and reduction --------------------------------------------------------------------------------

def test_free_housing_has_six_rigid_body_modes(coarse_mesh):
    f = fh.full_fe_frequencies(coarse_mesh, n=8, clamped=None, rigid_sets=())
    # six zero frequencies (numerically: below 1e-3 of the first elastic one), then elastic modes
    assert np.all(f[:6] < 1e-3 * f[6]) and f[6] > 50.0


#: the factorisation "auto" takes on the coarse tet4 mesh (below SMALL_FE_DOF) in the default run, the others slow
FE_SOLVERS = [pytest.param(s, marks=() if s == "superlu" else pytest.mark.slow) for s in available_solvers()]


@pytest.mark.parametrize("solver", FE_SOLVERS)
def test_full_fe_frequencies_agree_with_scipy_eigsh(coarse_mesh, solver):
    """Two methods on the same K, M (base clamped, seats RBE2): SciPy's eigsh with its own SuperLU (COLAMD), and
    the shift-invert driver with the given factorisation; both converge ARPACK to machine precision, so the
    frequencies agree to round-off (1e-9 relative: measured ≈ 1e-13 on this mesh)."""
    K, M = stiffness_mass(coarse_mesh.points, coarse_mesh.tets, fh.SEED002_STEEL)
    T, _ = fh.rbe2_transformation(coarse_mesh)
    lam = eigsh((T.T @ K @ T).tocsc(), k=6, M=(T.T @ M @ T).tocsc(), sigma=0.0, return_eigenvectors=False)
    f_ref = np.sqrt(np.sort(lam)) / (2 * np.pi)
    f = fh.full_fe_frequencies(coarse_mesh, n=6, matrices=(K, M), solver=solver)
    assert np.allclose(f, f_ref, rtol=1e-9, atol=0)


def test_reduced_frequencies_match_full_fe_within_one_percent(coarse, coarse_mesh):
    """First 10 modes, same boundary conditions (base clamped, seats RBE2): the reduction error only."""
    f_full = fh.full_fe_frequencies(coarse_mesh, n=10, centres=coarse.interface_centres)
    f_red = coarse.f_reduced_hz[:10]
    assert np.all(np.abs(f_red / f_full - 1) < 0.01)
    # Rayleigh–Ritz: a reduced model is never softer than the full one (1e-9: eigen-solver round-off)
    assert np.all(f_red >= f_full * (1 - 1e-9))
    assert coarse.mode_basis.shape[1] == 24 + 30 and coarse.n_static == 24   # 4 seats × 6 RBE2 modes


def test_reduction_cache_round_trip_and_key(coarse_mesh, coarse):
    from pathlib import Path

    from gearbox_mbs.fem.craig_bampton import _cache_key
    assert not coarse.cached and coarse.cache_file.endswith(".npz")
    b = reduce_housing(coarse_mesh, n_modes=30, cache_dir=Path(coarse.cache_file).parent)
    assert b.cached and b.cache_file == coarse.cache_file
    for name in ("mode_basis", "stiffness_reduced", "mass_reduced", "f_reduced_hz", "inertia_local"):
        np.testing.assert_array_equal(getattr(b, name), getattr(coarse, name))
    for name in coarse.interface_names:
        np.testing.assert_array_equal(b.interface_nodes[name], coarse.interface_nodes[name])
    with np.load(b.cache_file, allow_pickle=False) as f:       # readable without pickles
        assert "mode_basis" in f.files
    # other settings or another mesh → another cache entry
    s30 = dict(coarse.settings)
    s31 = {**s30, "n_modes": 31}
    assert _cache_key(coarse.mesh_hash, s30) != _cache_key(coarse.mesh_hash, s31)
    assert _cache_key(coarse.mesh_hash, s30) != _cache_key("0" * 64, s30)
    assert Path(coarse.cache_file).name == f"cb_{_cache_key(coarse_mesh.content_hash(), s30)}.npz"


# --- the FFRF body in Exudyn -------------------------------------------------------------------------

@pytest.mark.parametrize("marker", ["seat_markers", "seat_rigid_markers"])
def test_static_seat_force_matches_full_fe_with_rigid_seats(coarse, coarse_mesh, marker):
    """Force on a seat marker, Exudyn static solve vs K⁻¹F of the full FE (base clamped, seats RBE2)."""
    import exudyn as exu
    import exudyn.itemInterface as eii
    import scipy.sparse.linalg as sla
    from gearbox_mbs.fem.tet_fe import stiffness_mass

    seat, F = "seat-output-b", np.array([1.0e5, -2.0e5, 3.0e4])
    sc, mbs, h = _system(coarse)
    m = getattr(h, marker)[seat]
    mbs.AddLoad(eii.LoadForceVector(markerNumber=m, loadVector=F.tolist()))
    sp = mbs.AddSensor(eii.SensorMarker(markerNumber=m, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Position))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.staticSolver.verboseMode = 0
    exu.SolveStatic(mbs, ss)
    u_mbs = np.asarray(mbs.GetSensorValues(sp)) - coarse.interface_centres[seat]

    K, _ = stiffness_mass(coarse_mesh.points, coarse_mesh.tets)
    T, idx = fh.rbe2_transformation(coarse_mesh, centres=coarse.interface_centres)
    f = np.zeros(T.shape[1])
    f[idx[seat].start:idx[seat].start + 3] = F
    u_fe = sla.spsolve((T.T @ K @ T).tocsc(), f)[idx[seat]][:3]
    # static modes make Craig–Bampton exact for interface loads: agreement to solver round-off (1e-6 rel.)
    np.testing.assert_allclose(u_mbs, u_fe, rtol=1e-6, atol=1e-6 * np.abs(u_fe).max())
    assert np.linalg.norm(u_fe) > 1e-6          # a real deflection (µm range for 0.2 MN)


def test_ffrf_body_eigenfrequencies_equal_reduced_model(coarse):
    sc, mbs, h = _system(coarse, stiffness_damping=0.0)
    mbs.Assemble()
    f, _ = mbs.ComputeODE2Eigenvalues(convert2Frequencies=True, useSparseSolver=False)
    f = np.sort(np.asarray(f))
    # the fixed frame removes the 6 rigid motions: the FFRF body's modes are the reduced model's (1e-6 rel.)
    np.testing.assert_allclose(f[:10], coarse.f_reduced_hz[:10], rtol=1e-6)


def test_seat_acceleration_sensor_matches_harmonic_steady_state(coarse):
    """Harmonic seat force; Exudyn acceleration channel vs the modal frequency-domain solution."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    seat, f0, F0, beta = "seat-input-fixed", 150.0, 1.0e5, 1.0e-4     # Hz, N, s (ζ ≈ 9 % at 300 Hz)
    w = 2 * np.pi * f0
    sc, mbs, h = _system(coarse, stiffness_damping=beta)
    mbs.AddLoad(eii.LoadForceVector(markerNumber=h.seat_markers[seat], loadVector=[0, 0, 0],
                                    loadVectorUserFunction=lambda mbs, t, load: [0, F0 * np.sin(w * t), 0]))
    h.add_acceleration_sensor("top", seat)
    node = h.sensors["top"][1]
    assert node not in set(np.concatenate(list(coarse.interface_nodes.values())))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.endTime = 0.06
    ss.timeIntegration.numberOfSteps = 600
    ss.timeIntegration.generalizedAlpha.spectralRadius = 0.9
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    ch = h.channels()
    assert set(ch) == {"time", "housing_acc.top.x", "housing_acc.top.y", "housing_acc.top.z"}

    # reference: Mr q'' + β Kr q' + Kr q = Q sin ωt, Q = Σ w_i Ψ_iᵀ F (force spread by the marker weights)
    Psi = coarse.mode_basis.reshape(coarse.n_nodes, 3, -1)
    nodes, wts = coarse.interface_nodes[seat], coarse.interface_weights[seat]
    Q = np.einsum("i,im->m", wts, Psi[nodes, 1, :]) * F0
    X = np.linalg.solve(coarse.stiffness_reduced * (1 + 1j * w * beta) - w ** 2 * coarse.mass_reduced, Q)
    t = ch["time"]
    last = t >= t[-1] - 1 / f0                       # last forcing period: transients decayed (e^-10)
    for k, ax in enumerate("xyz"):
        a_ref = np.imag(-w ** 2 * (Psi[node, k, :] @ X) * np.exp(1j * w * t[last]))
        a_sim = ch[f"housing_acc.top.{ax}"][last]
        amp = np.abs(Psi[node, :, :] @ X).max() * w ** 2
        # 2 % of the amplitude: generalized-α at 67 steps per period + the decayed start transient
        assert np.max(np.abs(a_sim - a_ref)) < 0.02 * amp, ax
    assert amp > 0.1                                  # m/s²: the check is not on a zero signal


def test_seat_position_markers_use_few_nodes_at_the_exact_centre(coarse):
    from gearbox_mbs.mbs.housing import centre_nodes
    for name in coarse.interface_names:
        nodes, w = centre_nodes(coarse.points, coarse.interface_nodes[name], coarse.interface_centres[name])
        assert len(nodes) <= 4 and set(nodes) <= set(coarse.interface_nodes[name])
        # affine weights reproduce the seat centre to 1 nm (the marker is *at* the centre)
        assert np.linalg.norm(w @ coarse.points[nodes] - coarse.interface_centres[name]) < 1e-9
        assert w.sum() == pytest.approx(1.0, abs=1e-12)
    # the seat centres are on the shaft axes at z = ±0.65 m (area weights; 0.5 mm: mesh asymmetry)
    for name, (x, z) in SEAT_POS.items():
        np.testing.assert_allclose(coarse.interface_centres[name], [x, 0.0, z], atol=5e-4)


def test_sensor_node_choice_and_bad_arguments(coarse):
    sc, mbs, h = _system(coarse)
    n = h.sensor_node((0.4, 10.0, 0.0))              # far above: must be a node on the top wall
    assert coarse.points[n, 1] == pytest.approx(coarse.points[:, 1].max())
    assert set(h.seat_markers) == set(SEAT_NAMES)
    with pytest.raises(ValueError, match="node_or_position"):
        h.add_acceleration_sensor("bad", "seat-nowhere")
    with pytest.raises(ValueError, match="node_or_position"):
        h.add_acceleration_sensor("bad", 10 ** 7)
    h.add_acceleration_sensor("a", 0)
    with pytest.raises(ValueError, match="already exists"):
        h.add_acceleration_sensor("a", 1)


# --- look at it and the CLI --------------------------------------------------------------------------

def test_vtu_modes_and_time_series_round_trip(coarse, tmp_path):
    from gearbox_mbs.fem import vtu
    path = vtu.write_modes_vtu(coarse, tmp_path / "modes.vtu", n=3)
    m = meshio.read(str(path))
    assert m.points.shape == coarse.points.shape and "mode_03" in m.point_data
    assert np.linalg.norm(m.point_data["mode_01"], axis=1).max() == pytest.approx(1.0)
    q = np.zeros((3, coarse.mode_basis.shape[1]))
    q[1, 0] = 1.0
    pvd = vtu.write_time_series_vtu(coarse, tmp_path / "ts", [0.0, 0.1, 0.2], q)
    frame = meshio.read(str(tmp_path / "ts" / "housing_00001.vtu"))
    np.testing.assert_allclose(frame.point_data["displacement"].ravel(), coarse.mode_basis[:, 0])
    assert pvd.read_text().count("<DataSet") == 3


def test_cli_housing_json(capsys):
    from gearbox_mbs.cli import main
    # linear tets explicitly: the JSON contract and the reduction check, not the element (tet10, the
    # default, costs ≈ 30 s on first use; its frequencies are checked in the slow tests)
    assert main(["housing", "--mesh", "coarse", "--element", "tet4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["element"] == "tet4"
    assert {"n_nodes", "n_tets", "f_full_hz", "f_reduced_hz", "reduction_s", "cached"} <= set(out)
    assert len(out["f_full_hz"]) == len(out["f_reduced_hz"]) == 10
    assert np.all(np.abs(np.array(out["f_reduced_hz"]) / np.array(out["f_full_hz"]) - 1) < 0.01)
    assert main(["housing", "--mesh", "no/such/file.msh", "--json"]) == 2


@pytest.mark.slow
def test_quadratic_coarse_housing_reduces_within_one_percent(tmp_path):
    """tet10 variant of the coarse mesh (≈ 11k nodes): same 1 % criterion; softer than tet4 (locking)."""
    s10 = fh.summary("coarse", n_modes=30, cache_dir=tmp_path, element="tet10")
    s4 = fh.summary("coarse", n_modes=30, cache_dir=tmp_path, element="tet4")
    f_full, f_red = np.array(s10["f_full_hz"]), np.array(s10["f_reduced_hz"])
    assert np.all(np.abs(f_red / f_full - 1) < 0.01)
    # Rayleigh–Ritz on a richer space: the quadratic model is softer mode by mode
    assert np.all(f_full < np.array(s4["f_full_hz"]))
