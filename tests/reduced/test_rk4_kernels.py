"""RK4 engine: numba and numpy backends give identical numbers; Lyapunov exponent of the linear limit."""

import math

import numpy as np
import pytest

from gearbox_mbs.reduced import rk4_kernels as rk
from gearbox_mbs.reduced.planetary import OperatingPoint, StarTrainParameters, build_model, modal_analysis


def test_numba_equals_numpy_bitwise_including_per_cycle_parameters():
    p = StarTrainParameters()
    m = build_model(p)
    tab = rk.make_tables(m, 16)
    rng = np.random.default_rng(1)
    nc, nper = 6, 12
    y0 = rng.uniform(-1, 1, (nc, 8))
    om = np.full((nc, nper), m.omega_hat(OperatingPoint(9000.0, 3e6))) * rng.uniform(0.99, 1.01, (nc, nper))
    b = rk.make_batch(y0, om, rng.uniform(2000, 4000, (nc, nper)), rng.uniform(0.08, 0.12, (nc, nper)),
                      rng.uniform(0.9, 1.1, (nc, 1)), rng.uniform(0.1, 0.4, nc), 0.2)
    a, la = rk.integrate_cells(m, tab, b, nper, 4, backend="numba", lyapunov_d0=1e-7, n_trans_lyap=2)
    c, lc = rk.integrate_cells(m, tab, b, nper, 4, backend="numpy", lyapunov_d0=1e-7, n_trans_lyap=2)
    # same operations in the same order: identical to the last bit
    assert np.array_equal(a, c)
    assert np.array_equal(la, lc)
    ta, da = rk.integrate_dense(m, tab, y0[0], om[0, 0], 3000.0, 0.1, 1.0, 0.2, 0.2, 3, backend="numba")
    tb, db = rk.integrate_dense(m, tab, y0[0], om[0, 0], 3000.0, 0.1, 1.0, 0.2, 0.2, 3, backend="numpy")
    assert np.array_equal(da, db)


@pytest.mark.slow  # compiles a second parallel kernel (~6 s)
def test_general_per_cell_kernel_equals_numpy_bitwise():
    m = build_model(StarTrainParameters())
    tab = rk.make_tables(m, 16)
    rng = np.random.default_rng(2)
    # 5 cells: not a whole block of the three-planet kernel, and per-cycle damping
    b = rk.make_batch(rng.uniform(-1, 1, (5, 8)), 1.06, 3000.0, rng.uniform(0.08, 0.12, (5, 10)), 1.0, 0.2, 0.2)
    a, la = rk.integrate_cells(m, tab, b, 10, 3, kernel="scalar", lyapunov_d0=1e-7, n_trans_lyap=2)
    c, lc = rk.integrate_cells(m, tab, b, 10, 3, backend="numpy", lyapunov_d0=1e-7, n_trans_lyap=2)
    d, ld = rk.integrate_cells(m, tab, b, 10, 3, lyapunov_d0=1e-7, n_trans_lyap=2)
    assert np.array_equal(a, c) and np.array_equal(la, lc)
    assert np.array_equal(a, d) and np.array_equal(la, ld)


def test_lyapunov_of_linear_limit_is_slowest_modal_decay():
    # b = 0, ε = 0: the tangent dynamics is the damped linear system, λ1 = max Re(s) · T per period
    p = StarTrainParameters(backlash=0.0, eps=0.0)
    m = build_model(p)
    op = OperatingPoint(9000.0, 3e6)
    w = m.omega_hat(op)
    n = m.n_q
    Kq, Cq = m.H @ m.A, m.H @ np.diag(p.zeta * m.c_unit) @ m.A
    S = np.block([[np.zeros((n, n)), np.eye(n)], [-Kq, -Cq]])
    lam_ref = np.linalg.eigvals(S).real.max() * 2 * math.pi / w
    tab = rk.make_tables(m, 64)
    b = rk.make_batch(np.zeros(8), w, op.torque_sun, p.zeta, 0.0, 0.0, 0.2)
    _, lam = rk.integrate_cells(m, tab, b, 400, 2, lyapunov_d0=1e-7, n_trans_lyap=100)
    assert lam_ref < 0
    # finite-time average over 300 periods of an oscillating separation: 2 % of the exponent
    assert abs(lam[0] - lam_ref) < 0.02 * abs(lam_ref)
    # and the modal damping ratios quoted by modal_analysis are those of the same eigenvalues
    mo = modal_analysis(m)
    s = np.linalg.eigvals(S)
    s = s[s.imag > 0]
    assert np.isclose(np.max(-s.real / np.abs(s)), mo.damping_ratio.max(), rtol=1e-9)
