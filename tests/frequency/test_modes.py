"""Complex modes and energy shares of the whole gearbox (gearbox_mbs.frequency.modes, .linearisation).

References: closed forms (damped oscillator roots, the whirl of a spinning disc, the two-mass axial shuttle
on the fixed bearing, the torsional gear pair on its mesh stiffness) — independent of the code; an invariant
(the component matrices add up to the model's); and the issue's reading of the seed gearbox's ≈ 41 Hz mode.
Gearbox cases at the test size (8/8 shaft elements, 6 slices per half).
"""

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse as sps

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.fem.shaft_fe import gyroscopic_matrix
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.frequency.modes import DENSE_MAX, complex_modes, component_matrices, modes_at
from gearbox_mbs.mbs.builder import drive_gains, train_layout


def _disc(m=10.0, ip=2.0, id_=1.2, k=4e6, kz=9e6, kr=3e5, kphi=7e5, spin=300.0, alpha=0.0):
    """One rigid disc node [u_x, u_y, u_z, θ_x, θ_y, φ] on springs, spinning at ``spin`` [rad/s]."""
    M = np.diag([m, m, m, id_, id_, ip])
    K = np.diag([k, k, kz, kr, kr, kphi])
    G = gyroscopic_matrix(M, np.array([spin])).toarray()
    return M, alpha * M + G, K


def _disc_closed_form(m=10.0, ip=2.0, id_=1.2, k=4e6, kz=9e6, kr=3e5, kphi=7e5, spin=300.0):
    """Undamped natural frequencies [rad/s]: bouncing x/y, axial, torsion, backward and forward tilt whirl
    (I_d ω² ∓ I_p Ω ω − k_r = 0)."""
    root = math.sqrt((ip * spin) ** 2 + 4 * id_ * kr)
    return sorted([math.sqrt(k / m)] * 2 + [math.sqrt(kz / m), math.sqrt(kphi / ip),
                                              (-ip * spin + root) / (2 * id_), (ip * spin + root) / (2 * id_)])


def test_damped_oscillator_roots_are_exact():
    # m ẍ + c ẋ + k x = 0: λ = −ζω ± iω√(1−ζ²) (analytic)
    m, k, zeta = 3.0, 1.2e5, 0.07
    w = math.sqrt(k / m)
    lam, phi = complex_modes(np.array([[m]]), np.array([[2 * zeta * w * m]]), np.array([[k]]), 1)
    assert lam[0] == pytest.approx(complex(-zeta * w, w * math.sqrt(1 - zeta**2)), rel=1e-12)


def test_spinning_disc_whirl_matches_the_closed_form():
    M, C, K = _disc()
    lam, phi = complex_modes(M, C, K, 6)
    # dense first-order eigenproblem: round-off only
    assert np.allclose(np.sort(lam.imag), _disc_closed_form(), rtol=1e-10)
    assert np.allclose(lam.real, 0.0, atol=1e-8 * np.abs(lam).max())


@pytest.mark.slow      # ≈ 3 s under load: outside the default suite's budget, run in CI's selection
def test_sparse_path_finds_repeated_and_split_roots():
    # 80 discs with different tilt stiffness: > DENSE_MAX coordinates (shift-invert Arnoldi + inverse
    # iteration), every disc with an exactly repeated x/y bouncing pair; light mass-proportional damping
    # α = 2ζω shifts every root by −α/2 (analytic: C = αM commutes with nothing but is exact for M, K, G = 0 parts)
    blocks, want = [], []
    for i in range(80):
        kr = 3e5 * (1 + 0.05 * i)
        M, C, K = _disc(kr=kr, k=4e6 * (1 + 0.013 * i))
        blocks.append((M, C, K))
        want += _disc_closed_form(kr=kr, k=4e6 * (1 + 0.013 * i))
    M, C, K = (sps.block_diag([b[j] for b in blocks], format="csr") for j in range(3))
    assert M.shape[0] > DENSE_MAX
    n = 40
    lam, phi = complex_modes(M, C, K, n)
    assert np.allclose(lam.imag, np.sort(want)[:n], rtol=1e-9)
    # the shapes solve the quadratic eigenproblem and repeated roots get independent shapes
    for j in range(n):
        r = (lam[j] ** 2 * M + lam[j] * C + K) @ phi[:, j]
        assert np.linalg.norm(r) <= 1e-8 * np.linalg.norm(K @ phi[:, j])
    pairs = [j for j in range(n - 1) if abs(lam[j + 1] - lam[j]) <= 1e-9 * abs(lam[j])]
    assert pairs, "the x/y bouncing pairs are repeated roots"
    for j in pairs:
        a, b = phi[:, j], phi[:, j + 1]
        assert abs(np.vdot(a, b)) <= 1e-6 * np.linalg.norm(a) * np.linalg.norm(b)


@pytest.fixture(scope="module")
def test_gearbox_state():
    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    return loaded_state(linear_model(gb, sc), points_per_cycle=32)


def test_component_matrices_add_up_to_the_model(test_gearbox_state):
    st = test_gearbox_state
    M, _, K = st.matrices(st.omega0)
    comps = component_matrices(st)
    Ks = sum(k for k, _ in comps.values() if k is not None)
    Ms = sum(m for _, m in comps.values() if m is not None)
    # an invariant of the decomposition: nothing counted twice or left out (round-off of the sums)
    assert abs(Ks - K).max() <= 1e-12 * abs(K).max()
    assert abs(Ms - M).max() <= 1e-12 * abs(M).max()
    md = modes_at(st, None, 8)
    for sh in md.shares():
        assert sum(sh.values()) == pytest.approx(1.0, abs=1e-12)


def test_41_hz_mode_is_both_shafts_axial_on_the_fixed_bearing(test_gearbox_state):
    # the reading of the seed gearbox: the ≈ 41 Hz mode is both shafts moving axially on the fixed
    # bearing's axial spring
    md = modes_at(test_gearbox_state, None, 6)
    j = int(np.argmin(np.abs(md.f_hz - 41.0)))
    assert abs(md.f_hz[j] - 41.0) <= 1.5                      # test size: 41.3 Hz (full size 41.2 Hz)
    kin, strain = md.shares("kinetic")[j], md.shares("strain")[j]
    assert kin["shaft:input/axial"] + kin["shaft:output/axial"] >= 0.95
    assert min(kin["shaft:input/axial"], kin["shaft:output/axial"]) >= 0.15     # both shafts move
    assert max(strain, key=strain.get) == "bearing:input-fixed/axial"
    assert strain["bearing:input-fixed/axial"] >= 0.6


def _rigid_limit(f_of_factor, factors=(10.0, 50.0)) -> float:
    """Richardson extrapolation of f(a) = f∞ − c/a + O(1/a²) from two stiffness factors a (the residual
    compliance of the stiffened parts goes as 1/a)."""
    a, b = factors
    fa, fb = f_of_factor(a), f_of_factor(b)
    return (b * fb - a * fa) / (b - a), fa, fb


def _stiffened(a: float, mesh_scale: float = 1.0, radial_scale: float = 1e4, **kw):
    """The test-size seed gearbox with shaft steel a× stiffer (same density, E ≤ 1e13 Pa), undamped shafts,
    bearings radially ``radial_scale``× stiffer (axial unchanged), the mesh ``mesh_scale``× stiffer."""
    from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed

    steel = dataclasses.replace(seed.STEEL, youngs_modulus=seed.STEEL.youngs_modulus * a)
    gb = seed.gearbox(8, 8, 6, shaft_material=steel, shaft_damping_beta=0.0, **kw)
    return dataclasses.replace(
        gb, bearings=tuple(dataclasses.replace(b, radial_stiffness=b.radial_stiffness * radial_scale) for b in gb.bearings),
        meshes=(dataclasses.replace(gb.meshes[0], stiffness_scale=mesh_scale),))


def _mode_near(gb, f_hz: float, kinetic_parts) -> float:
    """Undamped natural frequency |λ|/2π [Hz] of the mode nearest ``f_hz`` whose kinetic energy is mostly in
    ``kinetic_parts``."""
    st = loaded_state(linear_model(gb, baseline.scenario("test")), points_per_cycle=16)
    md = modes_at(st, None, 8)
    cand = [j for j, sh in enumerate(md.shares("kinetic")) if sum(sh[p] for p in kinetic_parts) > 0.9]
    j = min(cand, key=lambda j: abs(md.f_hz[j] - f_hz))
    return abs(md.lam[j]) / (2 * math.pi)


def test_axial_shuttle_on_a_rigid_mesh_is_the_two_mass_closed_form():
    # rigid shafts, bearings radially rigid and a mesh 1000× stiffer: both shafts move axially as one body of
    # mass m1 + m2 on the fixed bearing's axial spring, f = √(k_a / (m1 + m2)) / 2π (closed form; masses from
    # the parameter set's sections and gears). With elastic shafts the halves of a herringbone let the shafts
    # shuttle apart by twisting the shaft body between them (and tilting on the bearings), which is why the
    # seed's mode sits at 41 Hz, not 48 Hz.
    gb0 = _stiffened(1.0)
    mass = drive_gains(gb0, train_layout(gb0))["mass"]
    ka = next(b.k_axial for b in gb0.bearings if b.name == "input-fixed")
    f0 = math.sqrt(ka / (mass["input"] + mass["output"])) / (2 * math.pi)
    parts = ("shaft:input/axial", "shaft:output/axial")
    f_inf, f10, f50 = _rigid_limit(lambda a: _mode_near(_stiffened(a, mesh_scale=1e3), f0, parts))
    assert f10 < f50 < f0                                   # the residual compliance lowers it, less and less
    # the extrapolated rigid limit: O(1/a²) remainder and the mesh's 1e-3 compliance, ≈ 0.05 %
    assert f_inf == pytest.approx(f0, rel=2e-3)


def test_torsional_pair_mode_is_the_closed_form_on_the_mesh_stiffness():
    # rigid shafts and bearings, frictionless mesh of constant stiffness: the torsional mode of the pair on
    # the drive spring, [J1 0; 0 J2] θ̈ + [k_p + k r1², k r1 r2; k r1 r2, k r2²] θ = 0 with k = 2 k_half cos²β_b
    # along the transverse line of action (both halves), r_i the base radii (closed form)
    from gearbox_mbs.geometry.involute import pair_geometry
    from gearbox_mbs.geometry.iso6336 import iso6336_stiffness

    gb0 = _stiffened(1.0, friction=0.0, stiffness_shape="mean")
    g = drive_gains(gb0, train_layout(gb0))
    pair = gb0.gear_pair(gb0.meshes[0])
    geom = pair_geometry(pair)
    k = 2 * iso6336_stiffness(pair, geometry=geom).k_mean * math.cos(geom.beta_b) ** 2
    r1, r2 = geom.rb1, geom.rb2
    Kt = np.array([[g["k_p"] + k * r1**2, k * r1 * r2], [k * r1 * r2, k * r2**2]])
    M = np.diag([g["J_polar"]["input"], g["J_polar"]["output"]])
    f_t = math.sqrt(np.linalg.eigvals(np.linalg.solve(M, Kt)).real.max()) / (2 * math.pi)
    parts = ("shaft:input/torsion", "shaft:output/torsion")
    f_inf, f10, f50 = _rigid_limit(lambda a: _mode_near(_stiffened(a, friction=0.0, stiffness_shape="mean"), f_t,
                                                        parts))
    assert f10 < f50 < f_t
    # extrapolated to rigid shafts: O(1/a²) remainder ≈ (f/f_shaft)⁴ < 0.1 %
    assert f_inf == pytest.approx(f_t, rel=3e-3)
