"""Harmonic response (gearbox_mbs.frequency.harmonic) and equivalent radiated power (.radiation).

References: the analytic FRF of a linear oscillator; the forced, parametrically excited oscillator integrated
in time (scipy, independent of the harmonic balance); the quasi-static limit of the gearbox (the loaded static
path, an analytic limit of the method); ERP of a plate in rigid piston motion (closed form); the time-domain
linear formulation of the gearbox (an independent method, slow).
"""

import math

import numpy as np
import pytest

from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.frequency.harmonic import coupled_harmonics, coupling_tensor, harmonic_sweep
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.frequency.radiation import C_AIR, RHO_AIR, SurfaceRadiation, exposed_triangles

# m ẍ + (c0 + c1 cos Ωt) ẋ + k0 (1 + ε cos Ωt) x = F0 + F1 cos(Ωt + φ)
M_, C0, C1, K0, EPS, F0, F1, PHI = 1.0, 0.1, 0.02, 1.0, 0.3, 0.2, 1.0, 0.4


def _hill(omega, eps=EPS, c1=C1, K=12):
    hs = np.arange(-K, K + 1)
    nus = hs * omega
    H = (1.0 / (K0 - M_ * nus**2 + 1j * C0 * nus))[:, None, None]
    dm = np.arange(-2 * K, 2 * K + 1)
    cJ = np.zeros((4 * K + 1, 1, 1), complex)
    cC = np.zeros_like(cJ)
    cJ[np.abs(dm) == 1] = 0.5 * K0 * eps
    cC[np.abs(dm) == 1] = 0.5 * c1
    E = np.zeros((len(hs), 1), complex)
    E[hs == 0] = F0
    E[hs == 1] = 0.5 * F1 * np.exp(1j * PHI)
    E[hs == -1] = 0.5 * F1 * np.exp(-1j * PHI)
    U, _ = coupled_harmonics(H, coupling_tensor(cJ, cC, hs, nus), E)
    return hs, U[:, 0]


def test_linear_oscillator_matches_its_frf():
    # no fluctuation: each harmonic is the analytic FRF, U₁ = ½F₁e^{iφ} / (k − mΩ² + icΩ)
    for omega in (0.3, 0.97, 2.5):
        hs, U = _hill(omega, eps=0.0, c1=0.0)
        assert U[hs == 1][0] == pytest.approx(0.5 * F1 * np.exp(1j * PHI) / (K0 - M_ * omega**2 + 1j * C0 * omega),
                                              rel=1e-12)
        assert U[hs == 0][0] == pytest.approx(F0 / K0, rel=1e-12)
        assert np.all(np.abs(U[np.abs(hs) > 1]) < 1e-15)


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_parametric_oscillator_matches_time_integration():
    from scipy.integrate import solve_ivp

    omega = 0.8           # between the parametric resonances 2ω₀/2 and 2ω₀/3: a stable periodic response
    hs, U = _hill(omega)

    def rhs(t, y):
        c = C0 + C1 * math.cos(omega * t)
        k = K0 * (1 + EPS * math.cos(omega * t))
        return [y[1], (F0 + F1 * math.cos(omega * t + PHI) - c * y[1] - k * y[0]) / M_]

    T = 2 * math.pi / omega
    n_per = 200                                  # ζ = 0.05: transients decay as e^{-0.05 t}, 1e-20 by 160 periods
    t = np.linspace((n_per - 4) * T, n_per * T, 4 * 256, endpoint=False)
    sol = solve_ivp(rhs, (0, n_per * T), [0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t)
    c = np.fft.fft(sol.y[0]) / len(t)                       # 4 periods: harmonic h at bin 4h
    for h in range(0, 4):
        ref = c[4 * h]
        # two independent methods: Hill with 12 harmonics (truncation ≈ ε¹² ≈ 1e-6) and a 1e-12 integration
        assert abs(U[hs == h][0] - ref) <= 1e-6 * max(abs(c[4]), 1e-12)
    # the fluctuation does matter here: the first harmonic moves by 3 % against the plain FRF
    _, U0 = _hill(omega, eps=0.0, c1=0.0)
    assert abs(U[hs == 1][0] - U0[hs == 1][0]) > 0.02 * abs(U0[hs == 1][0])


@pytest.fixture(scope="module")
def gearbox_state():
    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    return loaded_state(linear_model(gb, sc), points_per_cycle=64)


@pytest.mark.slow      # ≈ 3 s under load: outside the default suite's budget, run in CI's selection
def test_quasi_static_limit_is_the_loaded_static_path():
    # with a stiff speed drive (2 kHz instead of 20 Hz: the train cannot swing on it) the loaded static path is
    # the static solution, and far below every mode the response is that path (an analytic limit)
    from gearbox_mbs.mbs.linear_model import assemble_linear_model

    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    st = loaded_state(assemble_linear_model(gb, sc, cutoff_hz=None, compiled=False, drive_frequency=2000.0),
                      points_per_cycle=256)
    first = harmonic_sweep(st, [0.5], method="first-order")   # GMF 0.2 Hz, the lowest mode 41 Hz
    coupled = {K: harmonic_sweep(st, [0.5], n_coupled=K) for K in (6, 31)}
    for hm in st.halves:
        stat = 2 * np.abs(np.fft.fft(hm.force_k)[1:5]) / st.n_grid
        name = f"mesh_force.{hm.name}"
        # first-order: exact in this limit by construction; inertia and damping at 0.2 Hz ≈ (0.2/41)² ≈ 2e-5
        assert np.allclose(np.abs(first.channels[name][0]), stat, rtol=1e-4)
        # coupled harmonics: converge to it with the number K kept (quasi-statically every harmonic couples with
        # its full static compliance — the slowest case; at speed K = 6 is converged, validation note)
        err = {K: np.max(np.abs(np.abs(sw.channels[name][0]) / stat - 1)) for K, sw in coupled.items()}
        assert err[31] <= 1.5e-3 and err[31] < err[6]
    assert not first.contact_lost.any()


def test_channels_and_lines_of_the_sweep(gearbox_state):
    sw = harmonic_sweep(gearbox_state, [300.0, 600.0])
    assert [ln.label for ln in sw.lines] == ["1xGMF", "2xGMF", "3xGMF", "4xGMF"]
    assert np.allclose(sw.frequency_hz()[:, 0], [125.0, 250.0])           # 25 teeth
    d = sw.as_dict()
    assert set(d["channels"]["mesh_force.pinion-gear.L"]) == {"1xGMF", "2xGMF", "3xGMF", "4xGMF"}
    for name in ("dte.pinion-gear.R", "bearing_force.output-b.y", "torque.input"):
        assert len(d["channels"][name]["1xGMF"]) == 2


def test_piston_plate_radiates_the_closed_form():
    # a 0.6 × 0.4 m plate in rigid piston motion U along its normal: ERP = ½ ρ c A (νU)² (closed form)
    P = np.array([[0, 0, 0], [0.6, 0, 0], [0.6, 0.4, 0], [0, 0.4, 0]], float)
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    basis = np.tile([0.0, 0.0, 1.0], 4)[:, None]
    rad = SurfaceRadiation(P, tri, basis)
    nu, U = 2 * math.pi * 250.0, 3e-7
    p = rad.power(np.array([U]), nu)
    assert p.sum() == pytest.approx(0.5 * RHO_AIR * C_AIR * 0.24 * (nu * U) ** 2, rel=1e-12)
    # tangential motion radiates nothing
    rad_t = SurfaceRadiation(P, tri, np.tile([1.0, 0.0, 0.0], 4)[:, None])
    assert rad_t.power(np.array([U]), nu).sum() == pytest.approx(0.0, abs=1e-30)
    # the quadratic form used by the sweep gives the same power
    assert nu * nu * np.real(rad.power_forms()["total"][0, 0]) * U * U == pytest.approx(p.sum(), rel=1e-12)


def test_erp_quadratic_forms_sum_the_triangles_per_region():
    # a box with arbitrary nodal motion: ν² qᴴ A_r q equals the triangle sum of each region (two routes)
    P, tri = _box((0, 0, 0), (0.5, 0.3, 0.2))
    rng = np.random.default_rng(3)
    rad = SurfaceRadiation(P, tri, rng.normal(size=(3 * len(P), 4)), outer=np.ones(len(tri), bool))
    q = rng.normal(size=4) + 1j * rng.normal(size=4)
    nu = 2 * math.pi * 400.0
    p_tri = rad.power(q, nu)
    forms = rad.power_forms()
    for reg, pw in rad.region_power(p_tri).items():
        assert nu * nu * np.real(q.conj() @ forms[reg] @ q) == pytest.approx(pw, rel=1e-10)
    assert nu * nu * np.real(q.conj() @ forms["total"] @ q) == pytest.approx(p_tri.sum(), rel=1e-10)


def _box(lo, hi, inward=False):
    """Triangulated box surface, normals outward (or inward)."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    P = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], float)
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 4, 7, 3)]
    T = []
    for a, b, c, d in quads:
        T += [(a, b, c), (a, c, d)]
    T = np.array(T)
    return P, (T[:, ::-1] if inward else T)


def test_only_the_outer_skin_of_a_hollow_box_radiates():
    Po, To = _box((0, 0, 0), (1, 1, 1))
    Pi, Ti = _box((0.2, 0.2, 0.2), (0.8, 0.8, 0.8), inward=True)          # cavity walls face the inside
    P = np.vstack([Po, Pi])
    T = np.vstack([To, Ti + len(Po)])
    # the outer faces see the outside; the cavity faces' normals hit the opposite cavity wall
    assert exposed_triangles(P, T).tolist() == [True] * 12 + [False] * 12


@pytest.mark.slow
def test_harmonic_lines_match_the_time_domain_linear_formulation():
    """Against the time-domain linear formulation (Exudyn, trapezoidal rule) in steady state at three speeds,
    no contact lost: an independent method (time stepping through the sliced mesh laws)."""
    from gearbox_mbs.post.signal import fit_gear_lines
    from gearbox_mbs.simulation import Simulation

    gb, sc0 = baseline.gearbox("test"), baseline.scenario("test")
    st = loaded_state(linear_model(gb, sc0))                    # the default 1024 points per mesh cycle
    speeds = [300.0, 600.0, 900.0]
    sw = harmonic_sweep(st, speeds)
    assert not sw.contact_lost.any()
    channels = ("mesh_force.pinion-gear.L", "dte.pinion-gear.L", "bearing_force.input-fixed.y",
                "bearing_force.output-a.x", "torque.input")
    t_end, window = 0.25, 0.1
    for i, rpm in enumerate(speeds):
        sc = sc0.with_(speed_rpm=rpm, t_end=t_end, steady_start=t_end - window,
                       solver=sc0.solver.with_(steps_per_mesh=160, spectral_radius=1.0))
        res = Simulation(gb, sc, housing="rigid", quiet=True, formulation="linear").run()
        assert res.status == "ok"
        assert res["contact_fraction.pinion-gear.L"][res.time > t_end - window].min() == 1.0
        gmf = rpm / 60 * 25
        for ch in channels:
            fit = fit_gear_lines(res.time, res[ch], gmf, {"f1": rpm / 60, "f2": rpm / 60 * 25 / 32},
                                 t_start_s=t_end - window, n_harmonics=4)
            labels = list(fit.labels)
            for h in (1, 2):
                td = fit.amplitude[labels.index(f"{h}xGMF")]
                fd = abs(sw.channels[ch][i, h - 1])
                # 1×, 2×GMF within 5 % (the band); at 160 steps per mesh period the time stepping's own
                # error is ≈ 1–2 % at 2×GMF (80 steps: up to 7 % at 900 rpm, validation/frequency_domain.md)
                assert fd == pytest.approx(td, rel=0.05), (rpm, ch, h)
