"""Seed 004 star train: reduced model physics (modes, statics, linear steady state, convergence)."""

import numpy as np
import pytest

from gearbox_mbs.reduced import rk4_kernels as rk
from gearbox_mbs.reduced.planetary import (OperatingPoint, StarTrainParameters, build_model, dynamic_factors,
                                           mesh_frequency_hz, modal_analysis, static_solution)


def test_parameters_validated_with_field_name():
    with pytest.raises(ValueError, match="zeta"):
        StarTrainParameters(zeta=-0.1)
    with pytest.raises(ValueError, match="z_ring"):
        StarTrainParameters(z_ring=60)
    with pytest.raises(ValueError, match="speed_rpm"):
        OperatingPoint(speed_rpm=0.0)


def test_mesh_frequency_fixed_carrier():
    # f_m = z_s n_s / 60: 36 teeth at 1000 r/min = 600 Hz (not the seed's 2352 Hz)
    assert mesh_frequency_hz(36, 1000.0) == pytest.approx(600.0, abs=1e-12)


@pytest.mark.parametrize("n_planets", [3, 4])
def test_modal_reduced_equals_physical_and_planet_modes_degenerate(n_planets):
    m = build_model(StarTrainParameters(n_planets=n_planets))
    mo = modal_analysis(m)
    # two independent routes: eliminated coordinates vs 5-DOF K y = ω² M y with its rigid mode dropped
    np.testing.assert_allclose(mo.frequencies_hz, mo.frequencies_phys_hz, rtol=1e-9)
    # rigid-body mode of a star train: y_s = 1, every planet and the ring −1 (no mesh deformation)
    np.testing.assert_allclose(np.abs(mo.rigid_mode), 1.0, atol=1e-9)
    assert np.all(np.sign(mo.rigid_mode[1:]) == -np.sign(mo.rigid_mode[0]))
    # Lin & Parker: N+1 elastic torsional modes = 2 rotational + one planet mode of multiplicity N−1,
    # in which sun and ring do not move
    f = mo.frequencies_hz
    assert f.size == n_planets + 1
    rel = np.diff(f) / f[1:]
    assert np.sum(rel < 1e-9) == n_planets - 2
    pm = np.argmin(np.abs(mo.frequencies_phys_hz - f[1])) if n_planets > 2 else None
    Y = mo.shapes_phys
    # all modes at the degenerate frequency: sun and ring rows vanish (relative 1e-8 of the planet motion)
    idx = np.where(np.abs(mo.frequencies_phys_hz - mo.frequencies_phys_hz[pm]) < 1e-6 * f[1])[0]
    for k in idx:
        assert abs(Y[0, k]) + abs(Y[-1, k]) < 1e-8 * np.abs(Y[1:-1, k]).max()


def test_static_load_sharing_symmetric_equal_and_asymmetric_by_branch_stiffness():
    m = build_model(StarTrainParameters())
    op = OperatingPoint(9000.0, 3.0e6)
    st = static_solution(m, op)
    # symmetric train: every mesh carries T_s / (N r_bs cos β_b) (torque balance), to 1e-9 relative
    Fin = op.torque_sun / (3 * m.r_b[0] * m.cos_b)
    np.testing.assert_allclose(st.mesh_force, Fin, rtol=1e-9)
    np.testing.assert_allclose(st.load_share, 1.0, rtol=1e-9)
    # one planet branch 20 % stiffer on its sun mesh: branches are sp and rp springs in series between
    # sun and ring, so loads go as k_sp k_rp / (k_sp + k_rp)
    kap = np.array([1.2, 1.0, 1.0, 1.0, 1.0, 1.0])
    st2 = static_solution(m, op, kap)
    kb = kap[:3] * kap[3:] / (kap[:3] + kap[3:])
    np.testing.assert_allclose(st2.load_share, 3 * kb / kb.sum(), rtol=1e-9)


def _linear_steady(m, w, E, zeta, torque):
    """Analytic steady state of the linear limit (b = 0, ε = 0) at τ = kT: u_s + Im U, u' = Re(ωU)."""
    K = m.H @ m.A
    C = m.H @ np.diag(zeta * m.c_unit) @ m.A
    us = np.linalg.solve(K, m.f_unit * torque)
    Eh = E * np.exp(1j * m.phase_e)
    rhs = m.H @ ((1.0 + 1j * w * zeta * m.c_unit) * Eh)
    U = np.linalg.solve(-w ** 2 * np.eye(m.n_q) + 1j * w * C + K, rhs)
    return np.concatenate([us + U.imag, (w * U).real])


@pytest.mark.parametrize("speed_rpm", [6000.0, 9000.0])
def test_linear_limit_matches_analytic_steady_state_with_rk4_order(speed_rpm):
    p = StarTrainParameters(backlash=0.0, eps=0.0, te_amplitude=2e-5)
    m = build_model(p)
    op = OperatingPoint(speed_rpm, 3.0e6)
    w = m.omega_hat(op)
    ref = _linear_steady(m, w, 0.2, 0.1, op.torque_sun)
    errs = []
    for ns in (32, 64):
        tab = rk.make_tables(m, ns)
        b = rk.make_batch(np.zeros(8), w, op.torque_sun, 0.1, 0.0, 0.0, 0.2)
        out, _ = rk.integrate_cells(m, tab, b, 150, 2)
        errs.append(np.abs(out[0, -1] - ref).max())
    amp = np.abs(ref).max()
    # 64 steps/period: RK4 error well below 1e-4 of the response (0.1 nm on a ~0.6 dimensionless state)
    assert errs[1] < 1e-4 * amp
    # fourth order: halving h divides the error by ~16 (accept 11–22 for the asymptotic constant)
    assert 11.0 < errs[0] / errs[1] < 22.0


def test_dynamic_factors_static_limit():
    # no TE, no fluctuation, start at the static state: K_v = 1 on every mesh and K_ls = 1
    p = StarTrainParameters(te_amplitude=0.0, eps=0.0)
    m = build_model(p)
    op = OperatingPoint(9000.0, 3.0e6)
    st = static_solution(m, op)
    tab = rk.make_tables(m, 32)
    y0 = np.concatenate([st.u, np.zeros(4)])
    tau, y = rk.integrate_dense(m, tab, y0, m.omega_hat(op), op.torque_sun, p.zeta, m.b_hat, 0.0, 0.0, 5)
    f = dynamic_factors(m, op, tau, y)
    np.testing.assert_allclose(f["kv"], 1.0, atol=1e-9)   # equilibrium is exact up to round-off
    assert f["kls_sp"] == pytest.approx(1.0, abs=1e-9)


def test_backlash_shift_invariance_without_back_flank_contact():
    # With drive-flank contact and separation only (x > −b/2 always), g(x; b + Δ) = g(x − Δ/2; b): raising the
    # backlash by Δ shifts every mesh coordinate by Δ/2, i.e. u by Δ/2 · [1, 1, 1, 2] (x_rp = w − s), and
    # changes nothing else. This is why the backlash sweep of §3 in validation/seed004_planetary.md is flat.
    p = StarTrainParameters(te_amplitude=2e-5, eps=0.2)
    m = build_model(p)
    op = OperatingPoint(9000.0, 3.0e6)
    tab = rk.make_tables(m, 32)
    w, d = m.omega_hat(op), 0.3
    shift = np.concatenate([0.5 * d * np.array([1.0, 1.0, 1.0, 2.0]), np.zeros(4)])
    args = (w, op.torque_sun, p.zeta)
    tau, ya = rk.integrate_dense(m, tab, np.zeros(8), *args, 1.0, p.eps, 0.2, 60)
    _, yb = rk.integrate_dense(m, tab, shift, *args, 1.0 + d, p.eps, 0.2, 60)
    th = w * tau[:, None]
    x = ya[:, :4] @ m.A.T - 0.2 * np.sin(th + m.phase_e)
    assert x.min() > -0.5                      # the premise: no back-flank contact
    assert (x < 0.5).mean() > 0.1              # and the teeth do separate (the dead zone matters)
    # identical up to round-off (1e-9 of a unit state, far below the 1e-5 period tolerance)
    np.testing.assert_allclose(yb - shift, ya, atol=1e-9)
