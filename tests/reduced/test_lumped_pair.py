"""Lumped torsional pair (no Exudyn): static identity and the mesh natural frequency."""

import math

import numpy as np
import pytest

from gearbox_mbs.reduced.lumped_pair import LumpedPair

RB1, RB2, BB = 0.3223, 0.4125, math.radians(24.33)
J1, J2 = 150.0, 400.0
K = 3.8e9          # per half [N/m]


def pair(c_ratio=2e-5, load=lambda t: 560e3):
    return LumpedPair(J1, J2, RB1, RB2, BB, 25, 32, [lambda p: K, lambda p: K], [c_ratio, c_ratio], 2e-4,
                      k_p=1e7, k_d=1e5, reference=lambda t: (62.83 * t, 62.83, 0.0), load=load)


def test_static_dte_and_force():
    res = pair().simulate(0.3, 1e-4, rtol=1e-8)
    w = res["time"] > 0.25
    F = res["force"][w].sum(axis=1).mean()
    # torque balance of the gear: Σ F r_b2 cos β_b = T; deflection δ = F / ΣK along the normal
    assert F == pytest.approx(560e3 / (RB2 * math.cos(BB)), rel=1e-4)
    assert res["dte"][w].mean() == pytest.approx(F / (2 * K) / math.cos(BB), rel=1e-4)


@pytest.mark.slow      # ≈ 1.7 s: run in CI's selection
def test_mesh_mode_frequency():
    """Free vibration about the loaded state: the mesh mode of the undamped 2-DOF system (drive spring
    on the pinion, PD damping) — frequency from the FFT of the response vs the eigenvalue of the linear system."""
    res = pair(c_ratio=0.0, load=lambda t: 560e3 if t > 0 else 0.0).simulate(0.25, 5e-5, rtol=1e-8)
    t, x = res["time"], res["dte"]
    w = t > 0.02
    x = x[w] - x[w].mean()
    f = np.fft.rfftfreq(len(x), t[1] - t[0])
    X = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    band = (f > 200) & (f < 2000)     # above the drive mode (≈ 40 Hz)
    f_peak = f[band][np.argmax(X[band])]
    cb = math.cos(BB)
    kt = 2 * K * cb * cb
    Kmat = np.array([[1e7 + kt * RB1**2, kt * RB1 * RB2], [kt * RB1 * RB2, kt * RB2**2]])
    Minv = np.diag([1 / J1, 1 / J2])
    C = np.diag([1e5, 0.0])                       # the drive's speed gain damps the system
    Asys = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ Kmat, -Minv @ C]])
    f_mesh = max(np.linalg.eigvals(Asys).imag) / (2 * math.pi)
    # FFT bin 1/0.23 s ≈ 4.3 Hz
    assert f_peak == pytest.approx(f_mesh, abs=4.5)
