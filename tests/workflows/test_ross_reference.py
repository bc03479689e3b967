"""Reference rotors of the ROSS peer benchmark through the general linear formulation, our side only (no ROSS
needed): beam theory, mesh identities, the gear-body and linear-mesh parameters, and the time integration
against an independent numpy Newmark."""

import math

import numpy as np
import pytest

from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.fem.shaft_fe import PHI, UX
from gearbox_mbs.workflows import ross_reference as X
from gearbox_mbs.mbs.modal import timoshenko_pinned
from gearbox_mbs.mbs.shaft import section_properties
from gearbox_mbs.inputs.gears import HelicalGear, HerringboneGear
from gearbox_mbs.inputs.train import GearOnShaft, Mesh


def _timoshenko_spinning_pinned(sp, n: int, omega: float) -> tuple[float, float]:
    """Lowest two whirl frequencies [Hz] of mode n of a spinning pinned–pinned Timoshenko shaft.

    Separation u = U sin kz, ψ = Ψ cos kz (k = nπ/L, complex lateral coordinate, gyroscopic moment
    s ρI_p Ω ω with s = ±1, I_p = 2I) gives
    (κGA k² − ρAω²)(EI k² + κGA − ρIω² + s ρI_p Ω ω) − (κGA k)² = 0
    (Zu & Han, J. Appl. Mech. 59 (1992) S197, simply supported case); the smallest positive root for each s."""
    E, G, rho = sp["E"], sp["G"], sp["rho"]
    A, I, kap, L = sp["A"], sp["I"], sp["kappa"], sp["L"]
    k = n * math.pi / L
    kga = kap * G * A
    out = []
    for s in (1.0, -1.0):
        g = s * rho * 2 * I * omega
        c0 = E * I * k * k + kga
        poly = [rho * A * rho * I, -rho * A * g, -(kga * k * k * rho * I + rho * A * c0), kga * k * k * g,
                kga * k * k * c0 - kga * kga * k * k]
        r = np.roots(poly)
        r = r[(abs(r.imag) < 1e-6 * abs(r)) & (r.real > 0)].real
        out.append(float(r.min()) / (2 * math.pi))
    return tuple(sorted(out))


def _section(shaft_params):
    sh = R.single_train(shaft_params).shafts[0]
    p = section_properties(sh.segments[0], sh)
    mat = shaft_params.material
    return sh, dict(E=mat.youngs_modulus, G=mat.shear_modulus, rho=mat.density, A=p["area"], I=p["I"],
                    kappa=p["kappa"], L=shaft_params.length)


def test_single_shaft_on_rigid_bearings_matches_timoshenko_pinned():
    # 40 linear beam elements on a 2 m shaft: the first two bending frequencies converge to 0.2 %
    # (discretisation error of two-node elements ~ (kh)²/12 of mode 2 ≈ 0.08 %), so a 0.3 % band
    sh = R.SingleShaft(n_elements=40, bearing_k=1e13)
    res = X.single_frequencies(sh, n_modes=6)
    f = np.array(res["f_hz"])
    shaft, _ = _section(sh)
    for n, (a, b) in enumerate(((0, 1), (2, 3)), start=1):
        ft = timoshenko_pinned(shaft, n)
        assert abs(f[a] / ft - 1) < 3e-3 and abs(f[b] / ft - 1) < 3e-3
    assert res["energy"][0]["lateral"] > 0.99


def test_spinning_shaft_whirl_matches_timoshenko_gyroscopic_beam():
    # 30000 rpm on a Ø 0.3 m shaft: the gyroscopic split of mode 1 is ~9 % — the identity
    # G = Ω ρI_p N Nᵀ with I_p = 2 I_d (circular section) must reproduce both branches to 0.3 %
    # (24 elements: discretisation error of mode 1 ≈ 0.2 %, so a 0.4 % band)
    sh = R.SingleShaft(n_elements=24, bearing_k=1e13)
    om = 30000 * math.pi / 30
    res = X.single_frequencies(sh, n_modes=4, speed_rpm=30000.0)
    _, sp = _section(sh)
    fb, ff = _timoshenko_spinning_pinned(sp, 1, om)
    f = sorted(res["f_hz"][:2])
    assert ff / fb > 1.05                      # the effect is really there
    assert abs(f[0] / fb - 1) < 4e-3 and abs(f[1] / ff - 1) < 4e-3


def test_mesh_leaves_modes_normal_to_the_line_of_action_unchanged():
    # the mesh spring acts only along t = (sin α, cos α): each shaft's bending mode polarised normal to
    # t (with no torsion) is a mode of the coupled rotor at its uncoupled frequency (exact identity)
    rot = R.geared_rotor(10)
    coupled = np.array(X.geared_frequencies(rot, 0.0, 12)["f_hz"])
    loose = np.array(X.geared_frequencies(rot.with_(mesh_stiffness=1e-3), 0.0, 12)["f_hz"])
    # uncoupled: pairs of equal frequencies (x, y) of each shaft
    f1, f2 = loose[0], loose[2]
    assert abs(loose[1] / f1 - 1) < 1e-9 and abs(loose[3] / f2 - 1) < 1e-9
    for f in (f1, f2):
        assert np.min(np.abs(coupled / f - 1)) < 1e-7
    # ... and the mesh splits each pair: the coupled lowest mode is below both uncoupled ones
    assert coupled[0] < 0.97 * f1


def _case_model(varying: bool, n_elements=4, t_end=0.03, dt=2e-5, **kw):
    rot, case = R.geared_rotor(n_elements), R.time_case()
    table = None
    if varying:                     # a smooth mesh-periodic stiffness, ±30 %
        ph = np.arange(64) / 64
        table = tuple(1e9 * (1 + 0.3 * np.sin(2 * np.pi * ph)))
    return rot, case, table, X.case_model(rot, case, dt, stiffness_table=table, t_end=t_end, **kw)


def test_linear_mesh_force_is_the_spring_at_the_tabulated_stiffness():
    # what the model holds in its matrices (k̄ b bᵀ, c̄ b bᵀ) plus the law's force must be the whole spring
    # −(k(t) δ + c(t) δ̇) b with k(t) the table interpolated (np.interp, periodic) at the nominal pinion phase
    # Ω t z₁/2π and c = 2ζ √(k m_eq) — an independent evaluation of the law's definition (round-off only)
    rot, case, table, model = _case_model(True, cutoff_hz=None)
    law = model.half_meshes[0].law
    k_m, c_m = law.matrix_part()
    rng = np.random.default_rng(3)
    w, wt = rng.normal(size=12) * 1e-6, rng.normal(size=12) * 1e-3
    t = 0.0123
    phase = (case.omega * t * 20 / (2 * math.pi)) % 1.0
    k = np.interp(phase, np.arange(len(table) + 1) / len(table), table + table[:1])
    g1, g2 = (model.gear_half_nodes[(g, "L")] for g in ("gear1", "gear2"))
    m_eq = 1.0 / (law.b[5] ** 2 / model.layout.half_polar[("gear1", "L")]
                  + law.b[11] ** 2 / model.layout.half_polar[("gear2", "L")])
    c = 2 * case.mesh_damping_ratio * math.sqrt(k * m_eq)
    d, dt_ = law.b @ w, law.b @ wt
    total = -(k_m * d + c_m * dt_) * law.b + law.force_small(t, w, wt)
    assert np.allclose(total, -(k * d + c * dt_) * law.b, rtol=1e-12, atol=0)
    # the matrix part sits on the two gear nodes of the assembled stiffness
    idx = np.r_[model.block(g1), model.block(g2)]
    K0 = X.case_model(rot, case, 2e-5, t_end=0.03, cutoff_hz=None).K       # constant 1e9 N/m
    assert np.allclose((model.K - K0)[np.ix_(idx, idx)].toarray(), (k_m - 1e9) * np.outer(law.b, law.b), rtol=1e-9,
                       atol=1e-6 * k_m)
    # its Jacobian is the derivative of its force (linear in w, ẇ: exact)
    J = law.jacobian_small(t, w, wt, 1.0, 0.0)
    e = np.zeros(12)
    e[0] = 1e-6
    assert np.allclose(-(law.force_small(t, w + e, wt) - law.force_small(t, w, wt)) / 1e-6, J[:, 0], rtol=1e-6)


def test_mesh_deflection_is_zero_for_rigid_rolling_and_linear_in_translation():
    law = _case_model(False)[3].half_meshes[0].law
    alpha = R.geared_rotor().pressure_angle
    w = np.zeros(12)
    w[0] = 1e-6                                    # gear 1 moves 1 µm along x
    assert law.b @ w == pytest.approx(1e-6 * math.sin(alpha), rel=1e-12)
    w[0], w[1] = 0.0, 1e-6                         # ... along y
    assert law.b @ w == pytest.approx(1e-6 * math.cos(alpha), rel=1e-12)
    w[1], w[5], w[11] = 0.0, 1e-3, -1e-3 * 20 / 40     # both gears roll on each other (ratio z1/z2)
    assert abs(law.b @ w) < 1e-18


def test_gear_body_given_directly_reaches_the_model():
    # rigid translation along x: the kinetic energy 1ᵀ M_x 1 of each shaft is ρ A L + the gear mass given
    # (analytic: the annulus of the tooth geometry would give another mass); polar: ρ J L + I_p
    rot = R.geared_rotor(10)
    model = X.linear_model(R.geared_train(rot), 1000.0)
    mat, d, L = rot.material, rot.shaft_diameter, rot.shaft_length
    A = math.pi * d * d / 4
    for shaft, g in (("shaft1", rot.gear1), ("shaft2", rot.gear2)):
        o = [model.offsets[(shaft, i)] for i in range(rot.n_elements + 1)]
        ex, ep = np.zeros(model.n), np.zeros(model.n)
        ex[np.array(o) + UX] = 1.0
        ep[np.array(o) + PHI] = 1.0
        assert ex @ (model.M @ ex) == pytest.approx(mat.density * A * L + g.mass, rel=1e-12)
        assert ep @ (model.M @ ep) == pytest.approx(mat.density * A * d * d / 8 * L + g.Ip, rel=1e-12)


def test_herringbone_halves_share_a_gear_body_given_directly():
    # halves at ±o: 2 I_d,half + 2 (m/2) o² = I_d about the centre (parallel axes), masses and polar halves
    g = HerringboneGear(teeth=30, normal_module=0.01, helix_angle=math.radians(25), face_width=0.05, gap_width=0.02)
    gos = GearOnShaft("g", "s", g, z=0.0, mass=20.0, polar_inertia=0.4, diametral_inertia=0.3)
    m, jp, jd = gos.half_inertia()
    o = g.half_offsets[1]
    assert (m, jp) == (10.0, 0.2)
    assert 2 * jd + 2 * m * o * o == pytest.approx(0.3, rel=1e-12)


def test_gear_body_and_linear_mesh_parameters_are_validated():
    spur = HelicalGear(teeth=20, normal_module=0.01, helix_angle=0.0)
    with pytest.raises(ParameterError, match="given together"):
        GearOnShaft("g", "s", spur, mass=10.0)
    with pytest.raises(ParameterError, match="polar_inertia"):
        GearOnShaft("g", "s", spur, mass=10.0, polar_inertia=0.1, diametral_inertia=0.04)
    with pytest.raises(ParameterError, match="mass"):
        GearOnShaft("g", "s", spur, mass=-1.0, polar_inertia=0.1, diametral_inertia=0.1)
    with pytest.raises(ParameterError, match="exactly one"):
        Mesh("m", "a", "b", law="linear")
    with pytest.raises(ParameterError, match="law"):
        Mesh("m", "a", "b", linear_stiffness=1e9)
    with pytest.raises(ParameterError, match=r"stiffness_table\[1\]"):
        Mesh("m", "a", "b", law="linear", stiffness_table=(1e9, -1.0))
    with pytest.raises(ParameterError, match="friction"):
        Mesh("m", "a", "b", law="linear", linear_stiffness=1e9, friction=0.1)
    train = R.geared_train()
    import dataclasses

    helical = tuple(dataclasses.replace(g, gear=HelicalGear(teeth=g.gear.teeth, normal_module=0.01 * math.cos(0.2),
                                                            helix_angle=0.2, hand=h, face_width=0.05))
                    for g, h in zip(train.gears, (1, -1)))
    with pytest.raises(ParameterError, match="spur"):
        train.with_(gears=helical)
    with pytest.raises(ParameterError, match="n_elements"):
        R.GearedRotor(n_elements=9)
    # the benchmark gives E and G; ν = E/(2G) − 1 must give back G = 81.2 GPa
    assert R.ROSS_STEEL.shear_modulus == pytest.approx(81.2e9, rel=1e-12)


def test_nonlinear_builder_refuses_the_linear_mesh_law():
    from gearbox_mbs.mbs.builder import build_model
    from gearbox_mbs.inputs.scenario import Scenario

    with pytest.raises(ParameterError, match="linear formulation only"):
        build_model(R.geared_train(R.geared_rotor(4)), Scenario(speed_rpm=1000.0, torque=0.0))


def test_tvms_table_reproduces_ross_interpolation():
    # ROSS tabulates k over linspace(0, 2π/z₁, N) (end point included) and interpolates with np.interp of the
    # angle modulo the period; the N − 1 equally spaced table values must give the same interpolant
    th = np.linspace(0.0, 2 * math.pi / 20, 101)
    k = 1e9 + 1e8 * np.sin(2 * np.pi * th / th[-1]) ** 3
    table = X.tvms_table(th, k)
    _, case, _, _ = _case_model(False)
    model = X.case_model(R.geared_rotor(4), case, 2e-5, stiffness_table=table, t_end=0.01, cutoff_hz=None)
    law = model.half_meshes[0].law
    for t in (0.0, 1.234e-3, 0.0071, 0.5):
        phi = case.omega * t
        assert law.stiffness_damping(t)[0] == pytest.approx(np.interp(phi % th[-1], th, k), rel=1e-12)
    with pytest.raises(ParameterError, match="equally spaced"):
        X.tvms_table(th ** 2, k)


@pytest.mark.parametrize("varying", [False, True])
def test_exudyn_integration_of_the_general_model_matches_the_numpy_newmark(varying):
    # the same linear model integrated two independent ways: Exudyn's Newmark on the sparse superelement
    # (integrate_linear; the mesh's variation in the user function, modified Newton to 1e-8) and a numpy
    # Newmark with a rank-one mesh update; identical β, γ and Δt, so the samples must agree to the Newton
    # tolerance (1e-8 of the peak with margin: 1e-6), constant and time-varying mesh, condensed model
    rot, case, table, model = _case_model(varying, newton_rtol=1e-8)
    ex = X.time_response(rot, case, 2e-5, model=model)
    li = X.newmark_time_response(rot, case, 2e-5, model=model)
    assert ex["status"] == "ok"
    assert np.allclose(ex["time"], li["time"], atol=1e-12)
    for ch in X.CHANNELS:
        a, b = ex["channels"][ch], li["channels"][ch]
        assert np.max(np.abs(a - b)) < 1e-6 * np.max(np.abs(b)), ch


def test_condensed_response_matches_the_full_fe_system():
    # Craig–Bampton onto the gear nodes + fixed-interface modes below 10 kHz against the full FE system
    # (the condensation's error is the left-out modes above 10 kHz, 30× the 333 Hz mesh frequency):
    # gear and mesh channels to 1e-4 of their peak (numpy Newmark for both: no Newton tolerance involved)
    rot, case, table, red = _case_model(True, n_elements=10, cutoff_hz=10000.0)
    full = X.case_model(rot, case, 2e-5, stiffness_table=table, t_end=0.03, cutoff_hz=None)
    assert red.n_solved < full.n_solved
    a = X.newmark_time_response(rot, case, 2e-5, model=red)
    b = X.newmark_time_response(rot, case, 2e-5, model=full)
    for ch in X.CHANNELS:
        assert np.max(np.abs(a["channels"][ch] - b["channels"][ch])) < 1e-4 * np.max(np.abs(b["channels"][ch])), ch


@pytest.mark.parametrize("kw, field", [(dict(dt=5e-5, t_end=1e-6), "t_end"), (dict(dt=-5e-5, t_end=0.01), "dt"),
                                       (dict(dt=0.0, t_end=0.01), "dt")])
def test_time_responses_reject_a_step_or_span_without_steps(kw, field):
    # fewer than one step (t_end < dt/2) or a non-positive Δt: a ParameterError naming the field
    rot, case = R.geared_rotor(4), R.time_case()
    for fn in (X.time_response, X.newmark_time_response):
        with pytest.raises(ParameterError, match=field):
            fn(rot, case, **kw)


def test_campbell_rows_are_the_frequencies_at_each_speed_and_whirl_pairs_split_symmetrically():
    # one assembly reused over speeds must give the per-speed results; and gyroscopic splitting of a
    # lateral double mode is antisymmetric to first order in Ω: (f_forward + f_backward)/2 = f(0) up to
    # O((Ω/ω)²) — at 300 rpm about 1e-6 relative here (checked with a margin: 1e-4)
    rot = R.geared_rotor(4)
    cb = X.campbell(rot, [0.0, 300.0, 3000.0], n_modes=8)
    for i, sp in enumerate((0.0, 300.0, 3000.0)):
        assert np.allclose(cb[i], X.geared_frequencies(rot, sp, 8)["f_hz"], rtol=1e-10)
    f0 = cb[0]
    pairs = [j for j in range(len(f0) - 1) if abs(f0[j + 1] / f0[j] - 1) < 1e-6]     # double modes at rest
    assert pairs, "the geared rotor has lateral double modes"
    for j in pairs:
        lo, hi = cb[1, j], cb[1, j + 1]
        assert hi > lo                                        # they split with speed
        assert abs(0.5 * (lo + hi) / f0[j] - 1) < 1e-4
