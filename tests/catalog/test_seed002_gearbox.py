"""The seed 002/003 gearbox's bearings: the axial shuttle mode of both shafts on the fixed bearing against its
closed form, and the Palmgren stiffness set."""

import math

import numpy as np
import pytest
import scipy.linalg

from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.fem.shaft_fe import UZ
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.frequency.modes import modes_at


def _axial_mode(k_axial):
    """(undamped natural frequency |λ|/2π [Hz] of the mode with the most axial shaft kinetic energy — the
    axial damper's 10⁵ N·s/m would lower the damped one by up to 0.8 % on the softest spring —, its axial
    share, the model, the loaded state) at test size, rigid housing."""
    gb = seed.gearbox(input_elements=8, output_elements=8, slices_per_half=6, axial_stiffness=k_axial)
    model = linear_model(gb, baseline.scenario("test"))
    st = loaded_state(model, points_per_cycle=32)
    md = modes_at(st, None, 6)
    kin = md.shares("kinetic")
    ax = [k["shaft:input/axial"] + k["shaft:output/axial"] for k in kin]
    j = int(np.argmax(ax))
    return float(abs(md.lam[j])) / (2 * math.pi), ax[j], model, st


def _rigid_axial_translations(model, n):
    """(n, 2) rigid axial translation of every node of the input / the output shaft [m per m]."""
    E = np.zeros((n, 2))
    for (name, _), i0 in model.offsets.items():
        E[i0 + UZ, 0 if name == "input" else 1] = 1.0
    return E


def test_axial_mode_is_the_two_shaft_shuttle_on_the_fixed_bearing():
    """The ≈ 40 Hz mode is both shafts moving axially on the fixed bearing's axial spring (kinetic energy
    ≥ 95 % axial). Two references: (1) the closed form of the rigid shuttle, √(k_a / m_total) / 2π with
    m_total = 1ᵀM_zz 1 of both shafts with their gears, which a soft bearing approaches to first order in
    k_a (the rest of the model is a compliance in series): at 0.025 / 0.05 GN/m within 1.5 % and the
    deviation doubling with k_a (± 25 %); (2) at the nominal 0.6 GN/m, the model statically condensed onto the
    two shafts' rigid axial translations (Guyan; the mesh couples the axial motion into lateral and torsional
    deflection): the 2-DOF root equals the mode within 0.5 %."""
    dev = []
    for k in (2.5e7, 5.0e7):
        f, share, model, st = _axial_mode(k)
        M = st.matrices(st.omega0)[0]
        E = _rigid_axial_translations(model, M.shape[0])
        m_total = float(E.sum(axis=1) @ (M @ E.sum(axis=1)))
        assert 5e3 < m_total < 2e4 and share >= 0.95           # two mill shafts with their gears [kg]
        dev.append(1.0 - f / (math.sqrt(k / m_total) / (2 * math.pi)))
    assert 0.0 < dev[0] < dev[1] < 0.015
    assert dev[1] / dev[0] == pytest.approx(2.0, rel=0.25)
    f, share, model, st = _axial_mode(6.0e8)
    assert share >= 0.95 and 38.0 < f < 44.0
    M, _, K = (A.toarray() for A in st.matrices(st.omega0))
    E = _rigid_axial_translations(model, M.shape[0])
    assert (E.T @ K @ E).sum(axis=1)[0] == pytest.approx(6.0e8, rel=1e-3)   # the only axial ground spring
    U = np.linalg.svd(np.eye(M.shape[0]) - E @ np.linalg.pinv(E))[0][:, :M.shape[0] - 2]   # the other motions
    T = np.hstack([E, U])
    Kt, Mt = T.T @ K @ T, T.T @ M @ T
    R = np.vstack([np.eye(2), -np.linalg.solve(Kt[2:, 2:], Kt[2:, :2])])
    f_guyan = math.sqrt(scipy.linalg.eigh(R.T @ Kt @ R, R.T @ Mt @ R, eigvals_only=True)[0]) / (2 * math.pi)
    assert f == pytest.approx(f_guyan, rel=5e-3)


def test_palmgren_set_and_bad_choice():
    kr_in, kr_out, ka = seed.bearing_stiffnesses("palmgren")
    assert 8e9 < kr_in < 1.4e10 and 8e9 < kr_out < 1.4e10       # ≈ 11 GN/m at 690 kN (module docstring)
    # axial ≈ 2 tan²α k_r (loaded zone ±90°): the contact angle sets it
    assert ka / kr_in == pytest.approx(2 * math.tan(math.radians(seed.ROLLERS["input"][2])) ** 2, rel=0.15)
    assert seed.bearing_stiffnesses("nominal") == (3.0e9, 3.5e9, 0.6e9)
    with pytest.raises(ParameterError, match="bearing_stiffness"):
        seed.gearbox(bearing_stiffness="catalogue")
    with pytest.raises(ParameterError, match="gear_attachment"):
        seed.with_attachment(seed.gearbox(), "glued")
