"""Seed 001 power split on the Exudyn core: the seed's outputs for every pair, half, gear and bearing.

The same tables as :mod:`models.studies.power_split_study` (the lumped model), computed from an Exudyn
results file of :mod:`gearbox_mbs.catalog.scenarios.power_split` (perfect gears, steel beam shafts, 3000 r/min, G3
speed-controlled, 5222 N·m on each of G1 and G5), and the rigid-shaft cross-check of the two models.

Definitions (as in the lumped study): fluctuation amplitude = peak − mean over the steady window;
K_v = F_peak / F_static; Γ = (F_peak − F_mean) / F_static with F_static = 7561 N the geometric normal force
per half; DTE range = max − min; bearing radial force = |(F_x, F_y)|; every spectral number (dominant
lines, GMF amplitudes, labels) through :mod:`gearbox_mbs.post.signal`.

Vibration energy: the Exudyn results carry centre displacements of every half and one speed per shaft,
not the node velocities, so E_v = ½ Σ_halves [m (u̇_x² + u̇_y² + u̇_z²) + J (Ω − Ω̄)²] is evaluated with
central differences of the centre channels and the shaft's speed deviation (both halves of a gear take
their shaft's speed channel: the torsion between the halves is not in it). Masses and inertias are the
lumped model's half bodies (the same bodies, see ``seed.gearbox(gear_body='root')``).

Run: ``python models/studies/power_split_exudyn.py [--level coarse] [--t-end S] [--results FILE.npz]``
(without ``--results`` it runs the scenario: coarse, 0.25 s = 16 000 steps, measured 102 s wall / 58 s CPU
on the shared 2 cores; ``--rigid`` adds the rigid-shaft comparison, ≈ 2.5 min more).
``--runout`` instead runs the 2 µm G3 run-out in the Exudyn rigid limit and steel model (test level, 0.3 s,
≈ 50 s each) beside the lumped model with the matching boundaries (:func:`runout_exudyn`,
:func:`runout_lumped`; discussion in ``validation/seed001_power_split.md``).
"""

from __future__ import annotations

import sys
from pathlib import Path

if not __package__:   # run as a file (python models/studies/NAME.py): the checkout root makes ``models`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import math
from dataclasses import replace

import numpy as np

from gearbox_mbs.inputs.material import Material
from gearbox_mbs.reduced.power_split import HALVES
from gearbox_mbs.post.signal import amplitude_spectrum, find_peaks, label_peaks, phase_at
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed
from models.studies.power_split_study import GEARS, PAIRS, response_tables, static_normal_force
#: rigid-shaft limit: Young's modulus × this factor (the material check stops at 1e13 Pa), steel density
STIFF_FACTOR = 48.0
#: torsional stiffness of the G3 drive stub in the rigid limit = that of the steel 100 mm × 0.14 m stub [N·m/rad]
DRIVE_STUB_STIFFNESS = seed.STEEL.shear_modulus * math.pi * 0.1**4 / 32.0 / 0.14


def shaft_lines(f_mesh: float) -> dict[str, float]:
    """Shaft frequencies [Hz] named as in the lumped study: f3 (G3), f1 (G1/G5), f2 (G2/G4)."""
    z = {k: v[0] for k, v in seed.TEETH_BORE.items()}
    return {"f3": f_mesh / z["G3"], "f1": f_mesh / z["G1"], "f2": f_mesh / z["G2"]}


def _window(res, t_start=None):
    sel = res.window(t_start) if hasattr(res, "window") else np.ones(len(res.time), bool)
    return sel


def vibration_energy(res, sel) -> np.ndarray:
    """½ Σ (m |u̇|² + J (Ω − Ω̄)²) over all halves in the window [J] (see module docstring)."""
    lumped = {g.name: g for g in seed.lumped_model().gears}
    t = res.time[sel]
    e = np.zeros(len(t))
    for g in GEARS:
        m, jp = lumped[g].half_mass, lumped[g].half_inertia
        om = res[f"speed.{g}"][sel]
        dom = om - om.mean()
        for h in HALVES:
            for c in "xyz":
                key = f"centre.{g}.{h}.{c}"
                if key in res.channels:
                    v = np.gradient(res[key][sel], t)
                    e += 0.5 * m * v * v
            e += 0.5 * jp * dom * dom
    return e


def metrics(res, t_start: float | None = None) -> dict:
    """The seed's tables from one Exudyn run, over the steady window (or from ``t_start`` [s]).

    Same structure as :func:`models.studies.power_split_study.metrics`, plus ``path_power`` (power through
    each G3 mesh, Σ_halves F r_b3 cos β_b Ω₃ [W]) and ``bearing_balance`` (per gear, the window means of
    Σ bearing forces, Σ mesh forces on the gear and the momentum term m Δv / T, each (x, y, z) [N]; see
    :func:`bearing_balance`).
    """
    sel = _window(res, t_start)
    t = res.time[sel]
    fs = 1.0 / float(np.median(np.diff(t)))
    fm = float(res.metadata["mesh_frequency_hz"])
    shafts = shaft_lines(fm)
    fst = static_normal_force(seed.lumped_model())
    out = response_tables(lambda name: res[name][sel], fs, fm, shafts, fst)
    out["window_s"] = (float(t[0]), float(t[-1]))
    for p in PAIRS:
        for h in HALVES:
            out["mesh"][(p, h)]["gmf_amplitude"] = phase_at(res[f"mesh_force.{p}.{h}"][sel], fs, fm)[0]
            out["dte"][(p, h)]["gmf_amplitude"] = phase_at(res[f"dte.{p}.{h}"][sel], fs, fm)[0]
    for g in ("G1", "G5"):
        out["power"][g] = float(np.mean(res[f"torque.{g}"][sel] * res[f"speed.{g}"][sel]))
    out["power"]["input"] = float(np.mean(res["torque.G3"][sel] * res["speed.G3"][sel]))
    geo = {m: seed.pair_geometry(pr) for m, pr in seed.pairs().items()}
    om3 = np.abs(res["speed.G3"][sel])
    rb3 = {m: (geo[m].rb1 if seed.PAIRS[m][0] == "G3" else geo[m].rb2) for m in ("G2-G3", "G3-G4")}
    out["path_power"] = {m: float(np.mean(sum(res[f"mesh_force.{m}.{h}"][sel] for h in HALVES) * rb3[m]
                                          * math.cos(geo[m].beta_b) * om3)) for m in ("G2-G3", "G3-G4")}
    out["bearing_balance"] = bearing_balance(res, sel)
    e = vibration_energy(res, sel)
    spm = max(1, int(round(fs / fm)))
    n_cyc = len(e) // spm
    per_cycle = e[:n_cyc * spm].reshape(n_cyc, spm).mean(axis=1) if n_cyc else e[:1]
    out["vibration_energy"] = {"mean": float(e.mean()), "max": float(e.max()),
                               "per_cycle_min": float(per_cycle.min()), "per_cycle_max": float(per_cycle.max())}
    out["frequencies"] = {"mesh_hz": fm, **shafts, "df_hz": fs / len(t)}
    return out


def mesh_force_on(res, gear: str, sel) -> np.ndarray:
    """Mean total mesh force vector (x, y, z) acting *on* ``gear`` from all its meshes [N].

    The channels hold the force of the mesh's driver (core: the 'pinion') on its driven gear.
    """
    tot = np.zeros(3)
    for p, (_, _, drv, dvn) in seed.PAIRS.items():
        if gear not in (drv, dvn):
            continue
        sign = 1.0 if gear == dvn else -1.0
        for h in HALVES:
            tot += sign * np.array([np.mean(res[f"mesh_force_{c}.{p}.{h}"][sel]) for c in "xyz"])
    return tot


def shaft_mass(res, gear: str) -> float:
    """Mass of a gear with its shaft [kg] from the train in the results metadata (steel density)."""
    lumped = {g.name: g for g in seed.lumped_model().gears}
    lg = lumped[gear]
    m = 2.0 * lg.half_mass
    try:
        sh = next(s for s in res.metadata["gearbox"]["shafts"] if s["name"] == gear)
        rho = sh["material"]["density"]
        z_body = seed.FACE_WIDTH + 0.5 * seed.GROOVE_WIDTH
        for seg in sh["segments"]:
            lo, hi = seg["z_start"], seg["z_end"]
            out = max(0.0, min(hi, -z_body) - lo) + max(0.0, hi - max(lo, z_body))   # outside the gear body
            m += rho * math.pi / 4 * (seg["outer_diameter"] ** 2 - seg["inner_diameter"] ** 2) * out
    except (KeyError, StopIteration, TypeError):
        pass
    return m


def bearing_balance(res, sel) -> dict:
    """Per gear, means over the window [N]: Σ bearing forces (shaft on housing), Σ mesh forces on the gear,
    and the momentum term m Δv / T (Newton: Σ mesh − Σ bearing = m ā; m = gear + shaft, v = mean velocity of
    the two half centres at the window ends; the lightly damped lateral modes keep ā ≠ 0 over a finite
    window)."""
    out = {}
    t = res.time[sel]
    T = float(t[-1] - t[0])
    for g in GEARS:
        fb = sum(np.array([np.mean(res[f"bearing_force.{g}-{h}.{c}"][sel]) for c in "xyz"]) for h in HALVES)
        dv = np.zeros(3)
        for k, c in enumerate("xyz"):
            key = [f"centre.{g}.{h}.{c}" for h in HALVES]
            if all(kk in res.channels for kk in key):
                v = np.gradient(0.5 * (res[key[0]][sel] + res[key[1]][sel]), t)
                dv[k] = np.mean(v[-5:]) - np.mean(v[:5])
        out[g] = {"bearings": fb.tolist(), "meshes": mesh_force_on(res, g, sel).tolist(),
                  "inertia": (shaft_mass(res, g) * dv / T).tolist()}
    return out


# --------------------------------------------------------------------------------- rigid-shaft limit
def rigid_exudyn_train(level: str = "coarse"):
    """The Exudyn train in the rigid-shaft limit: shafts E × 48 (steel density), bearings at the half
    centres (as the lumped model's), drive at the G3 shaft end through a stub of the steel model's
    torsional stiffness (the controller must not damp G3 at 1600 Hz: the lumped input torque is
    constant), loads at the output shaft ends."""
    from gearbox_mbs.catalog.scenarios import power_split as sc

    stiff = Material(youngs_modulus=seed.STEEL.youngs_modulus * STIFF_FACTOR, poisson_ratio=seed.STEEL.poisson_ratio,
                     density=seed.STEEL.density, name="steel x48 stiffness")
    return sc.gearbox(level, material=stiff, bearing_z=0.5 * (seed.FACE_WIDTH + seed.GROOVE_WIDTH), coupling="end",
                      drive_coupling_stiffness=DRIVE_STUB_STIFFNESS)


def rigid_lumped_model(n_slices: int):
    """The lumped model matched to :func:`rigid_exudyn_train`: mesh phases 0 at t = 0 (the core starts every
    mesh at phase 0 relative to its driver's angle; the lumped default derives them from the layout),
    groove section stiffened by the same factor, the same slice count."""
    base = seed.lumped_model(n_slices=n_slices)
    gears = []
    for g in base.gears:
        kl, ka, kt = g.groove()
        gears.append(replace(g, groove_stiffness=(kl * STIFF_FACTOR, ka * STIFF_FACTOR, kt * STIFF_FACTOR)))
    meshes = tuple(replace(m, phase=0.0) for m in base.meshes)
    return replace(base, gears=tuple(gears), meshes=meshes)


def rigid_limit_comparison(level: str = "test", t_end: float | None = None, quiet: bool = True) -> dict:
    """Run both models in the rigid-shaft limit → {'exudyn', 'lumped', 'rows'}; rows per (pair, half):
    (mean Exudyn, mean lumped, GMF amplitude Exudyn, GMF amplitude lumped) [N]."""
    from gearbox_mbs.reduced.power_split import simulate
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import power_split as sc

    train = rigid_exudyn_train(level)
    scen = sc.scenario(level)
    ex = Simulation(train, scen, quiet=quiet, t_end=t_end).run()
    lm = rigid_lumped_model(train.meshes[0].slices_per_half)
    fm = lm.mesh_frequency_hz()
    n_cyc = int(round((ex.time[-1] - ex.metadata["steady_start"]) * fm))
    lr = simulate(lm, 0.02 + n_cyc / fm, 64, record_from=0.02, quiet=quiet)
    sel = ex.window()
    fs_ex = 1.0 / float(ex.time[1] - ex.time[0])
    fs_l = 1.0 / float(lr.time[1] - lr.time[0])
    rows = {}
    for p in PAIRS:
        for h in HALVES:
            k = f"mesh_force.{p}.{h}"
            rows[(p, h)] = (float(np.mean(ex[k][sel])), float(np.mean(lr[k])),
                            phase_at(ex[k][sel], fs_ex, fm)[0], phase_at(lr[k], fs_l, fm)[0])
    return {"exudyn": ex, "lumped": lr, "rows": rows}


# ------------------------------------------------------------------------------------ run-out of one gear
def torque_loaded(model, load_stiffness: float = 1e3):
    """The lumped model with the Exudyn model's output boundary: G1 and G5 carry their static load torque
    (half of the output torque each, on the output side) instead of a load shaft to constant speed; a token
    ``load_stiffness`` [N·m/rad] (≪ the 1e7 of the load shafts) keeps the free rotation of the train regular."""
    t_out = seed.pinion_torques(model.gear(model.input_gear).torque)["G1-G2"]
    gears = tuple(replace(g, torque=-t_out, torque_side=g.load_side, load_stiffness=load_stiffness)
                  if g.name in seed.LOAD_SHAFTS else g for g in model.gears)
    return replace(model, gears=gears)


def stub_series_supports(model, bearing_z: float = seed.BEARING_Z, kappa: float = 0.886):
    """The lumped model with the Exudyn steel model's lateral support of each half: its bearing (1 per half)
    in series with the bore-diameter shaft stub from the gear face to the bearing at ±``bearing_z`` [m], as a
    cantilever clamped at the gear body (bending L³/(3EI) + shear L/(κGA), κ [-] of a solid circle). An
    estimate (the gear body taken rigid, no tilt coupling): G3 6.6e8 N/m per half instead of 1e9."""
    length = bearing_z - (seed.FACE_WIDTH + 0.5 * seed.GROOVE_WIDTH)
    E, G = seed.STEEL.youngs_modulus, seed.STEEL.shear_modulus
    gears = []
    for g in model.gears:
        d = seed.TEETH_BORE[g.name][1]
        i, a = math.pi * d**4 / 64.0, math.pi * d * d / 4.0
        c = length**3 / (3 * E * i) + length / (kappa * G * a) + 1.0 / g.bearing_radial_stiffness
        gears.append(replace(g, bearing_radial_stiffness=1.0 / c))
    return replace(model, gears=tuple(gears))


RUNOUT_CHANNELS = ("mesh_force.G2-G3.L", "mesh_force.G3-G4.L", "mesh_force.G1-G2.L", "mesh_force.G4-G5.L",
                   "dte.G2-G3.L", "centre.G3.L.x", "centre.G3.L.y")


def shaft_line(t, x, f_hz: float, t_start: float) -> tuple[float, float]:
    """Amplitude [unit of x] and phase [rad] (A cos(2πf t + φ)) of the line at ``f_hz`` [Hz] in the samples ``x``
    at times ``t`` [s] from ``t_start`` [s] on: least-squares fit of cos, sin, a constant and a linear drift over the whole periods in the window
    (unbiased for a few periods; removing the trend first would take up to 0.6/n² of a line seen over n
    periods)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    keep = t >= t_start - 1e-9
    tt, xx = t[keep], x[keep]
    if tt.size < 2:
        raise ValueError(f"t_start = {t_start} is invalid: must leave at least 2 samples of the record "
                         f"[{t[0]:g}, {t[-1]:g}] s")
    n = int(np.floor((tt[-1] - tt[0]) * f_hz + 1e-6))
    if n < 1:
        span = float(tt[-1] - tt[0])         # > 0: two samples or more
        raise ValueError(f"f_hz = {f_hz} is invalid: must be ≥ {1.0 / span:.6g} Hz (one "
                         f"whole period in the {span:g} s window after t_start = {t_start} s)")
    keep = tt <= tt[0] + n / f_hz - 0.5 * (tt[1] - tt[0])
    tt, xx = tt[keep], xx[keep]
    w = 2.0 * np.pi * f_hz * tt
    A = np.column_stack([np.cos(w), np.sin(w), np.ones_like(tt), tt - tt.mean()])
    (a, b, _, _), *_ = np.linalg.lstsq(A, xx, rcond=None)
    return float(math.hypot(a, b)), float(math.atan2(-b, a))


def runout_exudyn(gear: str = "G3", e: float = 2e-6, phase: float = 0.0, *, variant: str = "steel",
                  level: str = "test", t_end: float = 0.3, window_s: float = 0.1, speed_rpm: float | None = None,
                  quiet: bool = True) -> dict:
    """Run-out ``e`` [m] (phase ``phase`` [rad], from +x at t = 0) of one gear in the Exudyn model → the lines at
    that gear's shaft frequency over the last ``window_s`` [s] of a ``t_end`` [s] run.

    ``variant='steel'``: :func:`gearbox_mbs.catalog.scenarios.power_split.gearbox` (steel shafts, bearings at ±0.26 m);
    ``'rigid'``: :func:`rigid_exudyn_train` (bearings at the half centres, stiff shafts, as the lumped model).
    ``speed_rpm`` [1/min] overrides the G3 speed. Returns {'lines': {channel: (amplitude [N, m], phase [rad])},
    'extremes': {channel: (min, max) over the window}, 'f_hz', 'stats', 'variant', 'slices'}.
    """
    from gearbox_mbs.mbs.builder import gear_eccentricity_deviations
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import power_split as sc

    if variant not in ("steel", "rigid"):
        raise ValueError(f"variant = {variant!r} is invalid: must be 'steel' or 'rigid'")
    train = rigid_exudyn_train(level) if variant == "rigid" else sc.gearbox(level)
    rpm = seed.INPUT_SPEED_RPM if speed_rpm is None else float(speed_rpm)
    # the run-out on every mesh and half of the gear; (e, ψ₀ from +x at t = 0) as in the lumped model
    scen = sc.scenario(level).with_(deviations=gear_eccentricity_deviations(train, {gear: (e, phase)}), t_end=t_end,
                                    steady_start=t_end - window_s, speed_rpm=rpm)
    ex = Simulation(train, scen, quiet=quiet).run()
    z = {k: v[0] for k, v in seed.TEETH_BORE.items()}
    f_gear = rpm / 60.0 * z["G3"] / z[gear]
    lines = {k: shaft_line(ex.time, ex[k], f_gear, t_end - window_s) for k in RUNOUT_CHANNELS}
    sel = ex.window()
    extremes = {k: (float(np.min(ex[k][sel])), float(np.max(ex[k][sel]))) for k in RUNOUT_CHANNELS}
    return {"lines": lines, "extremes": extremes, "f_hz": f_gear, "stats": dict(ex.stats), "variant": variant,
            "slices": train.meshes[0].slices_per_half, "gear": gear, "e": e, "phase": phase, "rpm": rpm}


def runout_lumped(gear: str = "G3", e: float = 2e-6, phase: float = 0.0, *, rigid: bool = False,
                  loads: str = "torques", supports: str = "bearings", n_slices: int = 6,
                  speed_rpm: float | None = None, t_end: float = 0.4, window_s: float = 0.1,
                  quiet: bool = True) -> dict:
    """The same run-out ``e`` [m], ``phase`` [rad] in the lumped model (``n_slices`` [-] per half, ``speed_rpm``
    [1/min] of G3, lines over the last ``window_s`` [s] of ``t_end`` [s]) → {'lines', 'f_hz', 'modes_hz'
    (natural frequencies 40–70 Hz), 'label'}.

    ``rigid``: :func:`rigid_lumped_model` (stiffened grooves, phases 0) instead of the default lumped model;
    ``loads``: 'torques' (the Exudyn outputs' boundary, :func:`torque_loaded`) or 'shafts' (the lumped default,
    load shafts to constant speed); ``supports``: 'bearings' (at the half centres) or 'stubs'
    (:func:`stub_series_supports`, the steel model's outboard bearings through the shaft stubs).
    """
    from gearbox_mbs.reduced.power_split import natural_frequencies, simulate

    lm = rigid_lumped_model(n_slices) if rigid else seed.lumped_model(n_slices=n_slices)
    rpm = seed.INPUT_SPEED_RPM if speed_rpm is None else float(speed_rpm)
    lm = replace(lm, input_speed_rpm=rpm, gears=tuple(
        replace(g, eccentricity=e, eccentricity_phase=phase) if g.name == gear else g for g in lm.gears))
    if loads == "torques":
        lm = torque_loaded(lm)
    elif loads != "shafts":
        raise ValueError(f"loads = {loads!r} is invalid: must be 'torques' or 'shafts'")
    if supports == "stubs":
        lm = stub_series_supports(lm)
    elif supports != "bearings":
        raise ValueError(f"supports = {supports!r} is invalid: must be 'bearings' or 'stubs'")
    z = {k: v[0] for k, v in seed.TEETH_BORE.items()}
    f_gear = rpm / 60.0 * z["G3"] / z[gear]
    lr = simulate(lm, t_end, 32, record_from=t_end - window_s, quiet=quiet)
    lines = {k: shaft_line(lr.time, lr[k], f_gear, t_end - window_s) for k in RUNOUT_CHANNELS}
    f = natural_frequencies(lm)
    return {"lines": lines, "f_hz": f_gear, "modes_hz": [float(x) for x in f[(f > 40.0) & (f < 70.0)]],
            "label": f"lumped{' rigid' if rigid else ''}, {loads}, {supports}"}


def runout_table(rows) -> str:
    """Markdown table of run-out lines: ``rows`` = ((label, result of :func:`runout_exudyn` or
    :func:`runout_lumped`), …)."""
    out = ["| model | f [Hz] | F G2-G3.L [N] | F G3-G4.L [N] | F G1-G2.L [N] | G3 centre [µm] | DTE G2-G3.L [µm] |",
           "|---|---|---|---|---|---|---|"]
    for label, r in rows:
        ln = r["lines"]
        cen = math.hypot(ln["centre.G3.L.x"][0], ln["centre.G3.L.y"][0]) * 1e6
        out.append(f"| {label} | {r['f_hz']:.2f} | {ln['mesh_force.G2-G3.L'][0]:.0f} | {ln['mesh_force.G3-G4.L'][0]:.0f} "
                   f"| {ln['mesh_force.G1-G2.L'][0]:.0f} | {cen:.2f} | {ln['dte.G2-G3.L'][0] * 1e6:.2f} |")
    return "\n".join(out)


# ------------------------------------------------------------------------------------------ tables
def comparison_table(mx: dict, ml: dict | None = None) -> str:
    """Markdown: seed | lumped (ideal) | Exudyn per pair and half (mesh force, K_v, Γ, DTE)."""
    hdr = ("| pair | half | seed amp. / peak [N] | lumped amp. / peak [N] | Exudyn mean [N] | Exudyn amp. / peak [N] "
           "| Exudyn GMF [N] | K_v | Γ | seed DTE amp. [µm] | Exudyn DTE amp. / range [µm] | Exudyn DTE lines [Hz] |")
    lines = [hdr, "|" + "---|" * 12]
    for (p, h), v in mx["mesh"].items():
        sa, sp = seed.SEED_MESH_FORCE[(p, h)]
        lm = f"{ml['mesh'][(p, h)]['amplitude']:.0f} / {ml['mesh'][(p, h)]['peak']:.0f}" if ml else "—"
        d = mx["dte"][(p, h)]
        dom = ", ".join(f"{f:g} ({lab})" for f, lab in d["dominant"])
        lines.append(f"| {p} | {h} | {sa} / {sp} | {lm} | {v['mean']:.0f} | {v['amplitude']:.0f} / {v['peak']:.0f} "
                     f"| {v['gmf_amplitude']:.0f} | {v['K_v']:.3f} | {v['Gamma']:.3f} | {seed.SEED_DTE[(p, h)] * 1e6:.2f} "
                     f"| {d['amplitude'] * 1e6:.3f} / {d['range'] * 1e6:.3f} | {dom} |")
    lines += ["", "| gear | half | seed max radial [µm] | Exudyn max radial [µm] | shape (axis ratio) | seed bearing radial [N] "
              "| Exudyn bearing radial mean [N] | radial amp. [N] | axial mean [N] | axial amp. [N] |", "|" + "---|" * 10]
    for (g, h), c in mx["centre"].items():
        b = mx["bearing"][(g, h)]
        lines.append(f"| {g} | {h} | {seed.SEED_CENTRE[(g, h)] * 1e6:.1f} | {c['max_radial'] * 1e6:.3f} "
                     f"| {c['shape']} ({c['axis_ratio']:.2f}) | {seed.SEED_BEARING[(g, h)]} | {b['radial_mean']:.0f} "
                     f"| {b['radial_amplitude']:.1f} | {b['axial_mean']:.1f} | {b['axial_amplitude']:.1f} |")
    p, ev = mx["power"], mx["vibration_energy"]
    lines += ["", f"Power: input {p['input'] / 1e3:.2f} kW, G1 {p['G1'] / 1e3:.2f} kW, G5 {p['G5'] / 1e3:.2f} kW; "
              f"through G2-G3 {mx['path_power']['G2-G3'] / 1e3:.2f} kW, G3-G4 {mx['path_power']['G3-G4'] / 1e3:.2f} kW. "
              f"Vibration energy per mesh cycle {ev['per_cycle_min']:.3e} … {ev['per_cycle_max']:.3e} J "
              f"(mean {ev['mean']:.3e} J). Window {mx['window_s'][0]:.3f}–{mx['window_s'][1]:.3f} s, "
              f"Δf = {mx['frequencies']['df_hz']:.1f} Hz."]
    for pair, pk in mx["mesh_lines"].items():
        lines.append(f"Lines of mesh_force.{pair}.L [Hz, N]: " + ", ".join(f"{f:g} {a:g} ({lab})" for f, a, lab in pk))
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------ figures
def figure_orbits(res):
    """Centre orbit (about its mean, steady window) of every gear half → Figure."""
    from models.studies.power_split_study import figure_orbits as orbits

    return orbits(res, res.window())


def figure_spectrum(res, channel: str = "mesh_force.G3-G4.R", fmax_hz: float = 3500.0):
    """Amplitude spectrum of one channel (steady window), mesh line and shaft sidebands labelled → Figure."""
    from gearbox_mbs.post.signal import spectrum_figure

    sel = res.window()
    fs = 1.0 / float(res.time[1] - res.time[0])
    fm = float(res.metadata["mesh_frequency_hz"])
    spec = amplitude_spectrum(res[channel][sel], fs)
    peaks = label_peaks(find_peaks(spec, n_peaks=14, threshold_db=50.0, fmax_hz=fmax_hz), fm, shaft_lines(fm),
                        df_hz=spec.df_hz, n_harmonics=3, n_sidebands=3)
    return spectrum_figure(spec, peaks, unit="N", title=f"{channel} (Exudyn)", fmax_hz=fmax_hz, db=True)


if __name__ == "__main__":
    import argparse
    import time

    import matplotlib.pyplot as plt

    from gearbox_mbs.post.results import Results
    from gearbox_mbs.simulation import Simulation
    from gearbox_mbs.catalog.scenarios import power_split as sc
    from models.studies.power_split_study import cases, metrics as lumped_metrics, run_case

    ap = argparse.ArgumentParser()
    ap.add_argument("--level", default="coarse")
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--results", default=None, help="existing results file (skip the run)")
    ap.add_argument("--rigid", action="store_true", help="also run the rigid-shaft comparison")
    ap.add_argument("--runout", action="store_true",
                    help="only the 2 µm G3 run-out comparison (rigid limit and steel, test level, 0.3 s each)")
    a = ap.parse_args()
    if a.runout:
        rows = [("Exudyn rigid limit", runout_exudyn(variant="rigid", quiet=False)),
                ("lumped rigid, torque loads", runout_lumped(rigid=True)),
                ("lumped rigid, load shafts", runout_lumped(rigid=True, loads="shafts")),
                ("Exudyn steel", runout_exudyn(variant="steel", quiet=False)),
                ("lumped (default), load shafts", runout_lumped(loads="shafts")),
                ("lumped, torque loads, stub supports", runout_lumped(supports="stubs"))]
        print(runout_table(rows))
        for label, r in rows:
            if "modes_hz" in r:
                print(f"{label}: natural frequencies 40–70 Hz {[round(f, 1) for f in r['modes_hz']]}")
            if "extremes" in r:
                lo, hi = r["extremes"]["mesh_force.G2-G3.L"]
                print(f"{label}: mesh_force.G2-G3.L between {lo:.0f} and {hi:.0f} N in the window")
        raise SystemExit(0)
    if a.results:
        res = Results.load(a.results)
    else:
        t0 = time.perf_counter()
        res = Simulation(sc.gearbox(a.level), sc.scenario(a.level), t_end=a.t_end).run()
        print(f"Exudyn {a.level}: {res.status}, {res.stats.get('steps')} steps, {time.perf_counter() - t0:.0f} s wall")
    model = cases()["ideal"]
    ml = lumped_metrics(run_case(model), model)
    print(comparison_table(metrics(res), ml))
    if a.rigid:
        cmp = rigid_limit_comparison(a.level, a.t_end)
        print("\n| pair | half | mean Exudyn [N] | mean lumped [N] | GMF Exudyn [N] | GMF lumped [N] |\n|---|---|---|---|---|---|")
        for (p, h), r in cmp["rows"].items():
            print(f"| {p} | {h} | {r[0]:.0f} | {r[1]:.0f} | {r[2]:.0f} | {r[3]:.0f} |")
    figure_orbits(res)
    figure_spectrum(res)
    plt.show()
