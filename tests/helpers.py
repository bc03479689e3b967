"""Helpers shared by several test files (test files do not import each other; ``tests/`` is on sys.path
through ``pythonpath`` in pyproject.toml, so test files and the subprocesses and sweep workers they start
import this module as ``helpers``)."""

import os
from pathlib import Path

import numpy as np

from gearbox_mbs.contact.mesh_force import quat_right_matrix
from gearbox_mbs.io import save_npz_atomic
from gearbox_mbs.workflows import sweep as sw
from gearbox_mbs.workflows.sweep_runners import oscillator_case

#: the tests folder and the checkout above it (models/, docs/, the committed mesh)
TESTS_DIR = Path(__file__).resolve().parent
REPO = TESTS_DIR.parent

from gearbox_mbs.reduced.harmonic_balance import FourierSeries, PeriodicSystem

BEARINGS = ("input-fixed", "input-floating", "output-a", "output-b")


def duffing(zeta=0.05, gamma=0.1, force=0.2):
    """x'' + 2ζx' + x + γx³ = F cos τ, through the generic system (cubic restoring law, k = γ)."""
    return PeriodicSystem(M=[[1.0]], C=[[2 * zeta]], K=[[1.0]], W=[[1.0]],
                          k=FourierSeries.from_harmonics(gamma), e=FourierSeries.zeros(1),
                          b=FourierSeries.zeros(1), F=FourierSeries.from_harmonics(0.0, [force]),
                          c_mesh=[0.0], nonlinearity="cubic")


def _duffing_roots(om, zeta, gamma, F):
    """Positive real a² of the first-order Duffing response a²[(1 − Ω² + ¾γa²)² + (2ζΩ)²] = F²."""
    sig = 1 - om ** 2
    r = np.roots([9 / 16 * gamma ** 2, 1.5 * gamma * sig, sig ** 2 + (2 * zeta * om) ** 2, -F ** 2])
    return np.sort(r[(np.abs(r.imag) < 1e-9 * np.abs(r)) & (r.real > 0)].real)


def mean_mesh_and_bearing_forces(res):
    """Steady-window means (x, y, z) [N] of the mesh force on the gear (L + R), the output bearings' and the
    input bearings' forces, and the sum over all four bearings."""
    w = res.window()

    def bearings(names):
        return np.array([sum(res[f"bearing_force.{b}.{a}"][w].mean() for b in names) for a in "xyz"])

    mesh = np.array([sum(res[f"mesh_force_{a}.pinion-gear.{h}"][w].mean() for h in "LR") for a in "xyz"])
    return mesh, bearings(("output-a", "output-b")), bearings(("input-fixed", "input-floating")), bearings(BEARINGS)


def housing_system(housing, **kw):
    import exudyn as exu
    from gearbox_mbs.mbs.housing import add_housing
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    return sc, mbs, add_housing(mbs, housing, **kw)


# ---- the sliced mesh law: node coordinates and finite-difference Jacobians
# node reference orientation: local x (beam axis) -> global z
P_REF = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])


def q_from(u, tilt_x, tilt_y, spin):
    """Node coordinates [u, Δp] for a rotation R = R_tilt R_z(spin) R_ref."""
    pz = np.array([np.cos(spin / 2), 0, 0, np.sin(spin / 2)])
    ang = np.hypot(tilt_x, tilt_y)
    ax = np.array([tilt_x, tilt_y, 0.0]) / ang if ang > 0 else np.array([1.0, 0, 0])
    pt = np.r_[np.cos(ang / 2), np.sin(ang / 2) * ax]
    # p = pt ⊗ pz ⊗ p_ref
    p = quat_right_matrix(P_REF) @ (quat_right_matrix(pz) @ pt)
    return np.r_[u, p - P_REF]


def fd_jacobians(law, t, q, qt, h=1e-9):
    """Central differences of −Q of ``law`` with respect to q (step h) and q_t (step 1e3 h)."""
    Jq = np.empty((14, 14))
    Jt = np.empty((14, 14))
    for i in range(14):
        d = np.zeros(14)
        d[i] = h
        Jq[:, i] = -(law.force(t, q + d, qt) - law.force(t, q - d, qt)) / (2 * h)
        Jt[:, i] = -(law.force(t, q, qt + 1e3 * d) - law.force(t, q, qt - 1e3 * d)) / (2e3 * h)
    return Jq, Jt


# ---- sweeps: injected faults, a small sweep, a Ctrl-C hook, a synthetic results file
FAULTY = "helpers:faulty_case"


def faulty_case(params, seed):
    """``oscillator_case`` with faults: ``fault`` = "raise", "exit-once" (kill the worker on the first attempt,
    flagged by the marker file ``marker``) or "exit-always"."""
    fault = params.get("fault", "")
    if fault == "raise":
        raise RuntimeError("injected failure for f_drive_hz=%g" % params["f_drive_hz"])
    if fault == "exit-once" and not Path(params["marker"]).exists():
        Path(params["marker"]).write_text("died once")
        os._exit(17)
    if fault == "exit-always":
        os._exit(17)
    return oscillator_case({k: v for k, v in params.items() if k not in ("fault", "marker")}, seed)


def small_sweep(runner="gearbox_mbs.workflows.sweep_runners:oscillator_case", lists=None, n=2, **base) -> sw.Sweep:
    """Six cases: 3 drive frequencies × 2 random damping draws, measurement noise from the case seed."""
    return sw.sweep_from_dict({
        "name": "small", "runner": runner, "seed": 7,
        "base": {"f_n_hz": 20.0, "noise_m": 1e-6, **base},
        "grid": {"f_drive_hz": [10.0, 18.0, 26.0]},
        **({"list": lists} if lists else {}),
        "random": {"n": n, "zeta": {"dist": "uniform", "low": 0.1, "high": 0.3}}})


def interrupt_after(n: int):
    """An ``on_case_done`` hook that raises KeyboardInterrupt (Ctrl-C) when the ``n``-th case is done."""
    done = []

    def hook(case, rec):
        done.append(case.id)
        if len(done) == n:
            raise KeyboardInterrupt
    return hook


def synthetic_results(path, f_m, amp_l, amp_r, acc_xyz, dte_pp, bearing_peak):
    """A results file in the docs/architecture.md contract with known lines at the mesh frequency ``f_m``."""
    t = np.arange(0, 1.0, 1 / 8192.0)
    w = 2 * np.pi * f_m
    arrays = {"time": t,
              "mesh_force.pinion-gear.L": 1e5 + amp_l * np.cos(w * t) + 0.2 * amp_l * np.cos(2 * w * t),
              "mesh_force.pinion-gear.R": 1e5 + amp_r * np.sin(w * t),
              "dte.pinion-gear.L": 1e-5 + 0.5 * dte_pp * np.cos(w * t),
              "dte.pinion-gear.R": 1e-5 + 0.25 * dte_pp * np.cos(w * t),
              "bearing_force.input-fixed.x": bearing_peak * 0.6 * np.ones_like(t),
              "bearing_force.input-fixed.y": bearing_peak * 0.8 * np.ones_like(t),
              "bearing_force.input-fixed.z": np.zeros_like(t),
              "bearing_force.output-floating.x": 0.5 * bearing_peak * np.cos(w * t)}
    for ax, a in zip("xyz", acc_xyz):
        arrays[f"housing_acc.seat-input-fixed.{ax}"] = a * np.cos(w * t + 1.0)
        arrays[f"housing_acc.top.{ax}"] = 0.1 * a * np.cos(w * t)
    # contract metadata keys; the steady window (from 0.2017 s) spans no whole number of mesh periods
    save_npz_atomic(path, arrays, {"status": "ok", "mesh_frequency_hz": f_m, "steady_start": 0.2017})


# ---- a seed-002-like pair (z 25/32, m_n 25 mm, β 26°, α_n 20°) for the mesh-law tests: the standard involute
# relations written out here, independent of gearbox_mbs.geometry
Z1, Z2, MN = 25, 32, 0.025
BETA, ALPHA_N = np.radians(26.0), np.radians(20.0)
ALPHA_T = np.arctan(np.tan(ALPHA_N) / np.cos(BETA))
R1, R2 = Z1 * MN / np.cos(BETA) / 2, Z2 * MN / np.cos(BETA) / 2
RB1, RB2 = R1 * np.cos(ALPHA_T), R2 * np.cos(ALPHA_T)
BETA_B = np.arctan(np.tan(BETA) * np.cos(ALPHA_T))
P_BT = np.pi * MN * np.cos(ALPHA_T) / np.cos(BETA)
A = R1 + R2
