"""Reduced (lumped) models: fold location on short branches, partial cell maps, the numba fallback warning,
basin/bifurcation CLI argument checks, the lumped pair's dead zone, the RK4 sweep kernel factory."""

import numpy as np
import pytest

from gearbox_mbs.reduced.continuation import ContinuationSettings, _locate_folds, continue_frc
from gearbox_mbs.reduced.harmonic_balance import FourierSeries, HarmonicBalance, PeriodicSystem
from helpers import _duffing_roots, duffing as _duffing  # the Duffing system and its analytic roots


def _duffing_upper_fold(zeta, gamma, F):
    """Ω of the upper (jump-down) fold of the one-harmonic Duffing response
    a²[(1 − Ω² + ¾γa²)² + (2ζΩ)²] = F²: the largest Ω with three positive roots a², bisected to 1e-12."""
    def n_roots(om):
        return len(_duffing_roots(om, zeta, gamma, F))
    a, b = 1.115, 1.5  # three solutions at 1.115 (inside the hysteresis band 1.110–1.119), one at 1.5
    assert n_roots(a) == 3 and n_roots(b) == 1
    while b - a > 1e-12:
        c = 0.5 * (a + b)
        a, b = (c, b) if n_roots(c) == 3 else (a, c)
    return 0.5 * (a + b)


def test_fold_crossed_by_the_only_step_of_a_two_point_branch_is_reported():
    zeta, gamma, F = 0.05, 0.1, 0.2
    hb = HarmonicBalance(_duffing(zeta, gamma, F), 1)
    # upper branch up to Ω = 1.1158, just below the upper fold (analytic Ω_f ≈ 1.1194)
    approach = continue_frc(hb, 0.5, 1.1158, settings=ContinuationSettings(max_domega=0.005), stability=False)
    assert approach.status == "ok" and not approach.folds
    # one arclength step of 0.5 over the fold, then stop: a branch of two points (used to raise IndexError)
    st = ContinuationSettings(ds=0.5, ds_max=1.0, max_domega=1.0, max_steps=1)
    br = continue_frc(hb, approach.omega[-1], 2.5, X0=approach.X[-1], settings=st, stability=False)
    assert br.omega.size == 2 and len(br.folds) == 1
    f = br.folds[0]
    # a fold is an Ω extremum of the curve: the located one lies beyond both points (upper fold)...
    assert f["omega"] >= br.omega.max()
    # ...and within the tolerance used for three-point parabola folds (1e-3 in Ω) of the analytic fold
    assert f["omega"] == pytest.approx(_duffing_upper_fold(zeta, gamma, F), abs=1e-3)
    assert f["index"] == 1 and min(br.amplitude) <= f["amplitude"] <= max(br.amplitude)


@pytest.mark.parametrize("w", [0.2, 0.5, 0.9])
def test_two_point_fold_is_exact_for_a_parabola(w):
    # Ω(s) = Ω_f − c (s − s_f)²: dΩ/ds is linear in s, so the tangent-based estimate is exact (identity)
    om_f, c, h = 1.3, 0.7, 0.4
    s = np.array([0.0, h])
    s_f = w * h
    om = om_f - c * (s - s_f) ** 2
    t = -2 * c * (s - s_f)
    amp = np.array([1.0, 2.0])
    (f,) = _locate_folds(s, om, amp, t)
    assert f["omega"] == pytest.approx(om_f, abs=1e-14)
    assert f["amplitude"] == pytest.approx(1.0 + w, abs=1e-14)  # linear in s between the two points


def test_folds_in_the_first_and_last_segment_of_a_three_point_branch_use_the_three_points():
    # Ω(s) = 1 − (s − s_f)² sampled at s = 0, 1, 2 (exact parabola: the vertex through three points is exact)
    s = np.array([0.0, 1.0, 2.0])
    for s_f, i in ((0.5, 1), (1.5, 2)):
        om = 1.0 - (s - s_f) ** 2
        t = -2 * (s - s_f)
        (f,) = _locate_folds(s, om, s.copy(), t)
        assert f["index"] == i and f["omega"] == pytest.approx(1.0, abs=1e-12)
        assert f["amplitude"] == pytest.approx(s_f, abs=1e-12)


# ---------------------------------------------------------------------------------------------- partial maps
def test_partial_map_fractions_and_boundary_count_only_computed_cells():
    from gearbox_mbs.reduced.cell_mapping import MapSpec, compute_map
    from gearbox_mbs.reduced.dynamics_classify import CLASS_CODES
    from gearbox_mbs.reduced.planetary import StarTrainParameters
    p = StarTrainParameters()
    # seed's speed-power plane, coarse: P1, P4 and chaotic cells on a 5 × 5 grid
    spec = MapSpec(plane="speed-power", grid=5, n_periods=60, n_steps=16, n_keep=8, k_max=4,
                   x_range=(4000.0, 20000.0), y_range=(1.5e6, 4.0e6))
    full = compute_map(p, spec, chunk_cells=6, quiet=True)
    part = compute_map(p, spec, chunk_cells=6, quiet=True, max_chunks=2)   # interrupted: 12 of 25 cells
    assert not part.meta["complete"]
    done = part.codes.ravel() >= 0
    assert done.sum() == 12 and part.missing_cells == 13 == part.summary()["missing_cells"]
    assert full.missing_cells == 0
    # each cell is independent of the chunking (the resume contract): the computed cells are the full map's
    sub = full.codes.ravel()[:12]
    assert np.array_equal(part.codes.ravel()[done], sub)
    assert len(set(sub.tolist())) > 1          # the check below is not trivially about one class
    for name, frac in part.fractions.items():  # fractions over the 12 computed cells, not the 25 of the grid
        assert frac == np.count_nonzero(sub == CLASS_CODES[name]) / 12
    assert sum(part.fractions.values()) == pytest.approx(1.0, abs=1e-12)
    # boundary: a computed cell whose class differs from a computed 4-neighbour (brute force)
    c, g = part.codes, spec.grid
    ref = np.zeros((g, g), dtype=bool)
    for i in range(g):
        for j in range(g):
            nb = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                  if 0 <= i + di < g and 0 <= j + dj < g]
            ref[i, j] = c[i, j] >= 0 and any(c[k, l] >= 0 and c[k, l] != c[i, j] for k, l in nb)
    assert np.array_equal(part.boundary, ref)
    assert part.summary()["boundary_fraction"] == ref.sum() / 12


# ---------------------------------------------------------------------------------------------- numba fallback
def test_dense_integration_without_numba_warns_once_with_the_reason_and_gives_the_numpy_numbers(monkeypatch):
    import warnings

    from gearbox_mbs.reduced import rk4_kernels as rk
    from gearbox_mbs.reduced.planetary import OperatingPoint, StarTrainParameters, build_model
    m = build_model(StarTrainParameters())
    tab = rk.make_tables(m, 8)
    args = (m, tab, np.full(8, 0.1), m.omega_hat(OperatingPoint(9000.0, 3e6)), 3000.0, 0.1, 1.0, 0.2, 0.2, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # the numpy backend asked for: no warning
        _, ref = rk.integrate_dense(*args, backend="numpy")
    monkeypatch.setattr(rk, "HAVE_NUMBA", False)
    monkeypatch.setattr(rk, "NUMBA_UNAVAILABLE", "import numba failed: ImportError: simulated")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        _, y = rk.integrate_dense(*args, backend="numba")
    assert len(rec) == 1 and issubclass(rec[0].category, RuntimeWarning)
    assert "simulated" in str(rec[0].message) and "numpy" in str(rec[0].message)
    assert np.array_equal(y, ref)               # the fallback is the numpy path itself


# ---------------------------------------------------------------------------------------------- basin CLI
@pytest.mark.parametrize("argv, field", [(["--random", "zeta-2e-4", "--zeta", "0.12"], "zeta = 0.12"),
                                         (["--random", "speed", "--plane", "speed-power"], "random = 'speed'"),
                                         (["--random", "zeta-4e-4", "--plane", "power-damping"], "random = 'zeta'")])
def test_cli_basin_rejects_a_random_parameter_that_would_silently_override_an_option(argv, field, capsys):
    from gearbox_mbs.cli import main
    # tiny map: without the check this ran (exit 0) and ignored --zeta / the swept axis
    assert main(["basin", "--grid", "2", "--periods", "40", "--steps", "16", "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err


def test_random_backlash_keeps_the_requested_fixed_damping():
    # --random backlash with --zeta: ζ is not drawn, every cell integrates the requested ζ (not the default)
    from gearbox_mbs.reduced.cell_mapping import MapSpec, cell_batch
    from gearbox_mbs.reduced.planetary import StarTrainParameters, build_model
    from gearbox_mbs.reduced.random_excitation import centred_case
    p = StarTrainParameters()
    spec = MapSpec(grid=3, n_periods=40, n_keep=32, zeta=0.13)
    rnd = centred_case("backlash", spec.speed_rpm, spec.power)
    batch = cell_batch(build_model(p), p, spec, np.arange(9), rnd)
    assert p.zeta != 0.13 and np.all(batch.zeta == 0.13)
    lo, hi = rnd.limits
    assert batch.b.shape == (9, 40) and lo <= batch.b.min() and batch.b.max() <= hi


# ---------------------------------------------------------------------------------------------- bifurcation CLI
@pytest.mark.parametrize("argv, rng", [(["--periods", "1000000000", "--keep", "1000000000"], "[32, 4096]"),
                                       (["-n", "100000", "--periods", "100000", "--keep", "1000"], "[32, 64]"),
                                       (["--periods", "400", "--keep", "10"], "[32, 200]")])
def test_cli_bifurcation_bounds_keep_before_integrating(argv, rng, capsys):
    from gearbox_mbs.cli import main
    # 10⁹ kept points × 400 values would need terabytes; 10⁵ values × 1000 points 6 GB; 10 points cannot
    # show a period-16 orbit: each is one stderr line naming the field, its value and the valid range
    assert main(["bifurcation", "--json", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"keep = {argv[-1]} is invalid" in err and rng in err


# ---------------------------------------------------------------------------------------------- lumped pair
def _lumped_pair(load):
    import math

    from gearbox_mbs.reduced.lumped_pair import LumpedPair
    K = 3.8e9   # per half [N/m]
    return LumpedPair(150.0, 400.0, 0.3223, 0.4125, math.radians(24.33), 25, 32, [lambda p: K, lambda p: 0.5 * K],
                      [2e-5, 2e-5], 2e-4, k_p=1e7, k_d=1e5, reference=lambda t: (62.83 * t, 62.83, 0.0), load=load)


def test_lumped_pair_mesh_law_is_the_shared_dead_zone_shifted_by_the_half_backlash():
    from gearbox_mbs.reduced.backlash import dead_zone, dead_zone_derivative
    lp = _lumped_pair(lambda t: 0.0)
    b, cb = lp.half_backlash, np.cos(lp.beta_b)
    # normal deflections across drive contact, the gap [−2 b_n, 0] and the back flank; a flank edge is
    # hit exactly (δ = 0) or approached to 1e-12 m; within ~1e-20 m (rounding of δ + b) the two could differ
    target = np.concatenate([np.linspace(-5 * b, 3 * b, 160), [1e-12, -1e-12, -2 * b + 1e-12, -2 * b - 1e-12]])
    for y0 in np.append(target / (cb * lp.rb1), 0.0):
        y = np.array([y0, 0.0, 1e-3, 2e-3])                      # δ from the pinion angle, a closing velocity
        d = cb * (lp.rb1 * y[0] + lp.rb2 * y[1])
        dd = cb * (lp.rb1 * y[2] + lp.rb2 * y[3])
        F = lp.mesh_forces(0.1, y)
        ks = np.array([K(0.0) for K in lp.half_stiffness])
        ref = ks * (dead_zone(d + b, b) + np.array(lp.c_ratio) * dd * dead_zone_derivative(d + b, b))
        # same law; (δ + b) − b vs δ differ by rounding of b only: 1e-20 m × 4e9 N/m ≈ 1e-10 N (atol 1e-6 N
        # keeps a margin of 1e4 on that; a wrong gap or flank would be off by ~1e5 N)
        assert np.allclose(F, ref, rtol=1e-12, atol=1e-6)


def test_lumped_pair_under_a_reversed_load_rests_on_the_back_flank_one_backlash_away():
    import math
    T = 56e3                                        # reversed load torque [N m]
    lp = _lumped_pair(lambda t: -T)
    res = lp.simulate(0.3, 1e-4, rtol=1e-8)
    w = res["time"] > 0.25
    cb = math.cos(lp.beta_b)
    F = res["force"][w].sum(axis=1).mean()
    # torque balance of the gear on the back flank: Σ F r_b2 cos β_b = −T (the pair is at rest in the window:
    # measured to 1e-15; 1e-4 allows a slower decay of the start-up transient with other solver settings)
    assert F == pytest.approx(-T / (lp.rb2 * cb), rel=1e-4)
    # normal deflection: the full backlash 2 b_n crossed, then F / ΣK of back-flank compression (−26 µm of the
    # −426 µm: the band 1e-4 of the total is 0.16 % of the compression term; measured 2e-16)
    delta = cb * res["dte"][w].mean()
    assert delta == pytest.approx(-2 * lp.half_backlash + F / (1.5 * 3.8e9), rel=1e-4)


# ---------------------------------------------------------------------------------------------- RK4 sweep kernel
def test_sweep_kernel_is_fourth_order_on_a_forced_linear_oscillator_and_compiled_from_the_python_path():
    from gearbox_mbs.reduced import time_sweep as ts
    zeta, f, om = 0.05, 0.3, 0.8
    # ω² x'' + 2ζω x' + x = f cos τ (τ = Ω t̄) through the generic system: linear law, unit mesh stiffness
    s = PeriodicSystem(M=[[1.0]], C=[[2 * zeta]], K=[[0.0]], W=[[1.0]], k=FourierSeries.from_harmonics(1.0),
                       e=FourierSeries.zeros(1), b=FourierSeries.zeros(1), F=FourierSeries.from_harmonics(0.0, [f]),
                       c_mesh=[0.0], nonlinearity="linear")
    A = f / (1 - om ** 2 + 2j * zeta * om)          # steady state x = Re(A e^{iτ}), periodic in τ with 2π
    z_exact = np.array([A.real, (1j * A).real])
    kern = ts._kernel()
    err = []
    for steps in (16, 32, 64):
        rec = np.empty((2 * steps, 1))
        z = kern(z_exact.copy(), om, 4, steps, 2, *ts._arrays(s, steps), rec)
        err.append(np.max(np.abs(z - z_exact)))
    # classical RK4: global error ∝ h⁴, ratio 16 per halving (asymptotically; 12–20 allows the h⁵ term)
    assert 12 < err[0] / err[1] < 20 and 12 < err[1] / err[2] < 20
    # and small: local error ~ (h/ω)⁵/120 ≈ 2e-7 per step (h = 2π/64, 1/ω = 1.25) over 256 steps ≲ 5e-5 |A|
    assert err[2] < 5e-5 * abs(A)
    # the compiled kernel is compiled from the very function the python path runs (not a patched copy)
    if kern is not ts._rk4_periods:
        assert kern.py_func is ts._rk4_periods
    rec_py, rec_nb = np.empty((2 * 16, 1)), np.empty((2 * 16, 1))
    a = ts._rk4_periods(z_exact.copy(), om, 2, 16, 2, *ts._arrays(s, 16), rec_py)
    b = kern(z_exact.copy(), om, 2, 16, 2, *ts._arrays(s, 16), rec_nb)
    assert np.allclose(a, b, rtol=1e-13, atol=1e-15) and np.allclose(rec_py, rec_nb, rtol=1e-13, atol=1e-15)


# ---------------------------------------------------------------------------------------------- output paths
@pytest.mark.parametrize("command", [["bifurcation", "--num", "2", "--periods", "40", "--keep", "32"],
                                     ["basin", "--grid", "2", "--periods", "40", "--steps", "16", "--quiet"]])
def test_cli_reduced_outputs_are_checked_before_the_computation(command, capsys, tmp_path):
    from gearbox_mbs.cli import main
    # --out was written after the computation, then --plot failed (exit 2 with a half set of outputs)
    blocker = tmp_path / "file"
    blocker.write_bytes(b"x")
    out = tmp_path / "map.npz"
    code = main([*command, "--backend", "numpy", "--out", str(out), "--plot", str(blocker / "x.png")])
    err = capsys.readouterr().err
    assert code == 2 and err == f"gearbox-mbs {command[0]}: error: --plot lies below a file, not a folder: {blocker}\n"
    assert not out.exists()
