"""Campbell diagram through the frequency-domain code (gearbox_mbs.frequency.campbell, .linearisation).

Reference (independent): ROSS 3.1.0 (``run_modal``, 40 Timoshenko elements per shaft) on the same geared
reference rotor (``catalog.gearboxes.ross_reference_rotor``), values printed by
``validation/ross_campbell_frequency_domain.py`` and tabulated in ``validation/ross.md``. Our model: 40 linear
Timoshenko FE elements per shaft, a mesh of law 'linear' (the frequency code takes its unloaded state).
Other checks: the tracked modes are the model's own roots at each speed (two paths of the same model, not
independent) and the refusals of input the unloaded state cannot represent.
"""

import numpy as np
import pytest

from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.frequency.campbell import campbell
from gearbox_mbs.frequency.linearisation import loaded_state
from gearbox_mbs.workflows import ross_reference as X

#: ROSS 3.1.0, geared rotor, 40 elements per shaft: first 16 natural frequencies [Hz] at shaft-1 speed [rpm]
ROSS_HZ = {
    0.0: (107.334, 115.643, 139.357, 149.289, 400.155, 400.155, 436.257, 436.257, 643.766, 654.467, 682.411,
          700.465, 958.457, 958.457, 1295.347, 1295.347),
    3000.0: (107.334, 115.643, 139.356, 149.290, 395.439, 404.800, 435.477, 437.036, 643.757, 654.474, 682.377,
             700.502, 946.475, 970.769, 1290.916, 1299.782),
    12000.0: (107.331, 115.645, 139.340, 149.306, 380.923, 418.263, 433.128, 439.366, 643.632, 654.578, 681.879,
              701.032, 912.589, 1009.577, 1277.645, 1313.107),
}


@pytest.fixture(scope="module")
def ross_campbell():
    return X.campbell_diagram(R.geared_rotor(40), sorted(ROSS_HZ), n_modes=16)


def test_ross_geared_rotor_campbell_matches_ross(ross_campbell):
    # both codes discretise the same Timoshenko shafts (ROSS: cubic lateral interpolation, ours linear), so the
    # frequencies differ by the discretisation: 0.035–0.27 % measured (the highest pair, 1.3 kHz, the largest;
    # ≤ 0.08 % for the first 12); a 0.3 % band on all 16 modes (0.1 % on the first 12) at every speed, and the
    # gyroscopic split of each whirl pair within 2 % of ROSS's (it grows to 9 % of the 400 Hz pair at 12 000 rpm)
    speeds = sorted(ROSS_HZ)
    for i, speed in enumerate(speeds):
        ours = np.sort(ross_campbell.f_hz[i])
        ref = np.array(ROSS_HZ[speed])
        assert np.all(np.isfinite(ours))
        assert np.max(np.abs(ours / ref - 1)) < 3e-3
        assert np.max(np.abs(ours[:12] / ref[:12] - 1)) < 1e-3
    f0 = np.sort(ross_campbell.f_hz[0])
    for i, speed in enumerate(speeds[1:], start=1):
        f, r = np.sort(ross_campbell.f_hz[i]), np.array(ROSS_HZ[speed])
        for a in (4, 6, 12):                              # the whirl pairs (double modes at rest)
            assert abs(f0[a + 1] / f0[a] - 1) < 1e-6
            split, split_ross = f[a + 1] - f[a], r[a + 1] - r[a]
            assert split > 0.002 * f0[a] and abs(split / split_ross - 1) < 0.02


def test_tracked_modes_are_the_roots_of_the_model_at_each_speed(ross_campbell):
    # the unloaded state adds nothing to a constant linear mesh: the tracked frequencies sorted are the
    # undamped roots of the model's own M, G, K (natural_frequencies; the same complex_modes, whose sparse
    # shift-invert gives the roots to ≈ 1e-6 relative depending on how many are asked)
    direct = X.campbell(R.geared_rotor(40), sorted(ROSS_HZ), 16)
    assert np.allclose(np.sort(ross_campbell.f_hz, axis=1), direct, rtol=1e-5)


def test_unloaded_state_of_a_linear_mesh_has_no_load_and_no_extra_stiffness():
    # constant linear mesh: w = 0, mean stiffness beyond k̄ b bᵀ exactly zero (its table has no variation)
    st = loaded_state(X.linear_model(R.geared_train(R.geared_rotor(4)), 1000.0), points_per_cycle=16)
    assert st.newton_iterations == 0 and not np.any(st.static()) and not np.any(st.k_mesh)
    assert st.n_grid == 16 and float(st.period_rev) == pytest.approx(1 / R.geared_rotor(4).gear1.teeth)


def test_linear_mesh_under_torque_is_refused():
    model = X.linear_model(R.geared_train(R.geared_rotor(4)), 1000.0)
    model.scenario = model.scenario.with_(torque=100.0)
    with pytest.raises(ParameterError, match="torque"):
        loaded_state(model)


def test_campbell_needs_increasing_speeds():
    st = loaded_state(X.linear_model(R.geared_train(R.geared_rotor(4)), 1000.0), points_per_cycle=16)
    with pytest.raises(ParameterError, match="speeds_rpm"):
        campbell(st, [3000.0, 0.0])


def test_unloaded_state_of_a_varying_linear_mesh_averages_its_variation_to_zero():
    # a ±30 % mesh-periodic stiffness table of N values sampled at N equally spaced grid points per cycle: the mean
    # of a periodic piecewise-linear interpolant over N equally spaced samples is the mean of its nodes for any
    # phase offset (analytic), which is the k̄ the model's K holds — so K̄_m = 0 to round-off, while the grid
    # Jacobians carry the ±30 % variation
    n = 16
    table = tuple(1e9 * (1 + 0.3 * np.sin(2 * np.pi * np.arange(n) / n)))
    model = X.linear_model(R.geared_train(R.geared_rotor(4), stiffness_table=table), 1000.0)
    st = loaded_state(model, points_per_cycle=n)
    b = model.half_meshes[0].law.b
    scale = 1e9 * float(np.max(np.abs(b))) ** 2          # largest entry of k̄ b bᵀ [N/m]
    assert np.max(np.abs(st.k_mesh)) < 1e-9 * scale
    spread = np.max(np.abs(st.jacobians[0]), axis=(1, 2))
    assert spread.max() == pytest.approx(0.3 * scale, rel=1e-9)     # the grid hits the table's peak sin = 1
