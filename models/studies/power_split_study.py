"""Seed 001 power split with the lumped model: the seed's outputs for every pair, half, gear and bearing.

Cases (all at 3000 r/min, 3183 N·m on G3; parameters in :mod:`gearbox_mbs.catalog.gearboxes.seed001_power_split`):

* ``ideal`` — perfect gears, point-symmetric layout, no gravity: internal excitation by the time-varying
  mesh stiffness only. The response is periodic with the mesh period.
* ``runout`` — as ``ideal`` plus a geometric eccentricity of 2 µm on every gear (radial run-out 4 µm,
  small against the tens of µm that ISO 1328 allows at these sizes), phases 0: brings the shaft lines (G3 50 Hz, G1/G5
  15.24 Hz, G2/G4 8.12 Hz) and the mesh sidebands that the seed reports. (10 µm would already drive the
  G3 mesh-force fluctuation to ±6 kN: a stiff herringbone mesh does not forgive run-out.)
* ``mirror_gravity`` — the mirror layout (both outputs below) with gravity along −y: what the seed's
  unequal bearing table looks like.
* ``located`` — every gear axially located at its left bearing (G3 not floating): the left/right load
  imbalance from the torsional wind-up of G3 between its halves (input at the left end).

Compute on import of :func:`run_study` (nothing runs at import); plots only under ``__main__``.
"""

from __future__ import annotations

import math

import numpy as np

from gearbox_mbs.geometry.involute import pair_geometry, static_forces
from gearbox_mbs.post.results import Results
from gearbox_mbs.reduced.power_split import HALVES, PowerSplitModel, natural_frequencies, simulate
from gearbox_mbs.post.signal import amplitude_spectrum, find_peaks, label_peaks
from gearbox_mbs.catalog.gearboxes import seed001_power_split as seed

GEARS = ("G1", "G2", "G3", "G4", "G5")
PAIRS = tuple(seed.PAIRS)


def cases(runout: float = 2e-6) -> dict[str, PowerSplitModel]:
    """The study's models by case name (see the module docstring)."""
    ecc = {g: (runout, 0.0) for g in GEARS}
    return {
        "ideal": seed.lumped_model(),
        "runout": seed.lumped_model(eccentricity=ecc),
        "mirror_gravity": seed.lumped_model(layout_kind="mirror", gravity=9.81),
        "located": seed.lumped_model(located="all"),
    }


def static_normal_force(model: PowerSplitModel) -> dict[str, float]:
    """Static normal force per helix half from geometry for an equal split [N] (ISO 21771, T / (r_b cos β_b))."""
    tq = seed.pinion_torques(model.gear(model.input_gear).torque)
    return {m.name: static_forces(pair_geometry(m.pair), tq[m.name], n_halves=2)["F_n"] for m in model.meshes}


def _fs(res: Results) -> float:
    return 1.0 / float(res.time[1] - res.time[0])


def _shaft_lines(res: Results) -> dict[str, float]:
    """Shaft-line labels of the spectra → frequency [Hz]: f3 (G3), f1 (G1), f2 (G2)."""
    sh = res.metadata["shaft_frequencies_hz"]
    return {"f3": sh["G3"], "f1": sh["G1"], "f2": sh["G2"]}


def dominant_frequencies(x, fs_hz: float, f_mesh: float, shafts: dict, n: int = 3) -> list[tuple[float, str | None]]:
    """The ``n`` strongest lines of ``x`` (frequency [Hz], gear-line label)."""
    spec = amplitude_spectrum(np.asarray(x), fs_hz)
    peaks = find_peaks(spec, n_peaks=n, threshold_db=60.0)
    peaks = label_peaks(peaks, f_mesh, shafts, df_hz=spec.df_hz, n_harmonics=4, n_sidebands=3)
    peaks = sorted(peaks, key=lambda p: -p.amplitude)[:n]
    return [(round(p.frequency_hz, 2), p.label) for p in peaks]


def orbit_shape(x, y) -> tuple[float, str]:
    """Axis ratio of the centre orbit (√ of the covariance eigenvalue ratio) and a shape word."""
    cov = np.cov(np.vstack([x - np.mean(x), y - np.mean(y)]))
    lam = np.linalg.eigvalsh(cov)
    ratio = float(math.sqrt(max(lam[0], 0.0) / lam[1])) if lam[1] > 0 else 1.0
    word = "near-circular" if ratio > 0.6 else ("elliptical" if ratio > 0.15 else "line-like")
    return ratio, word


def response_tables(channel, fs_hz: float, f_mesh: float, shafts: dict[str, float],
                    static: dict[str, float]) -> dict:
    """The per-pair, per-gear part of the seed's tables, shared by the lumped and the Exudyn study.

    Parameters
    ----------
    channel : callable
        ``channel(name) -> ndarray``: one channel over the steady window (mesh force [N], DTE [m],
        centre [m], bearing force [N]).
    fs_hz : sample rate of the window [Hz]
    f_mesh : mesh frequency [Hz]
    shafts : shaft-line labels → frequency [Hz] (f3, f1, f2)
    static : pair → geometric static normal force per half [N]

    Returns
    -------
    dict with ``mesh``, ``dte`` (keyed (pair, half)), ``centre``, ``bearing`` (keyed (gear, half)),
    ``mesh_lines`` (pair → [(frequency [Hz], amplitude [N], label)]) and an empty ``power`` and
    ``frequencies`` for the caller to fill (see :func:`metrics` for the definitions).
    """
    out = {"mesh": {}, "dte": {}, "centre": {}, "bearing": {}, "power": {}, "frequencies": {}}
    for p in PAIRS:
        for h in HALVES:
            f = channel(f"mesh_force.{p}.{h}")
            d = channel(f"dte.{p}.{h}")
            out["mesh"][(p, h)] = {
                "mean": float(f.mean()), "amplitude": float(f.max() - f.mean()), "peak_to_peak": float(np.ptp(f)),
                "peak": float(f.max()), "min": float(f.min()), "static": static[p],
                "K_v": float(f.max() / static[p]), "Gamma": float((f.max() - f.mean()) / static[p]),
                "contact_loss": bool(np.any(f <= 0.0))}
            out["dte"][(p, h)] = {
                "mean": float(d.mean()), "amplitude": float(0.5 * np.ptp(d)), "range": float(np.ptp(d)),
                "dominant": dominant_frequencies(d, fs_hz, f_mesh, shafts)}
    for g in GEARS:
        for h in HALVES:
            x, y = channel(f"centre.{g}.{h}.x"), channel(f"centre.{g}.{h}.y")
            r = np.hypot(x - x.mean(), y - y.mean())
            ratio, word = orbit_shape(x, y)
            out["centre"][(g, h)] = {"static_offset": float(math.hypot(x.mean(), y.mean())),
                                     "max_radial": float(r.max()), "axis_ratio": ratio, "shape": word,
                                     "dominant": dominant_frequencies(np.hypot(x, y), fs_hz, f_mesh, shafts)}
            fx, fy, fz = (channel(f"bearing_force.{g}-{h}.{c}") for c in "xyz")
            fr = np.hypot(fx, fy)
            out["bearing"][(g, h)] = {"mean_x": float(fx.mean()), "mean_y": float(fy.mean()),
                                      "radial_mean": float(math.hypot(fx.mean(), fy.mean())),
                                      "radial_amplitude": float(0.5 * np.ptp(fr)),
                                      "axial_mean": float(fz.mean()), "axial_amplitude": float(0.5 * np.ptp(fz))}
    out["mesh_lines"] = {}
    for p in PAIRS:
        spec = amplitude_spectrum(channel(f"mesh_force.{p}.L"), fs_hz)
        peaks = label_peaks(find_peaks(spec, n_peaks=10, threshold_db=40.0, fmax_hz=3500.0), f_mesh, shafts,
                            df_hz=spec.df_hz, n_harmonics=3, n_sidebands=3)
        out["mesh_lines"][p] = [(round(pk.frequency_hz, 2), round(pk.amplitude, 1), pk.label) for pk in peaks]
    return out


def metrics(res: Results, model: PowerSplitModel) -> dict:
    """The seed's tables from one run (the recorded window should be the steady state).

    Definitions (as the seed uses them, read from its numbers): fluctuation amplitude = peak − mean;
    K_v = F_peak / F_static; Γ = (F_peak − F_mean) / F_static with F_static the geometric normal force per
    half; DTE range = max − min of the DTE; vibration energy per mesh cycle = mean of ½ vᵀ M v over
    the window (per cycle: the same, the response being periodic) [J]; bearing radial force = |(F_x, F_y)|.
    """
    fs = _fs(res)
    fm = res.metadata["mesh_frequency_hz"]
    shafts = _shaft_lines(res)
    out = response_tables(lambda name: res[name], fs, fm, shafts, static_normal_force(model))
    for g in ("G1", "G5"):
        out["power"][g] = float(np.mean(res[f"torque.{g}"] * res[f"speed.{g}"]))
    t_in = model.gear(model.input_gear).torque
    out["power"]["input"] = float(np.mean(t_in * res[f"speed.{model.input_gear}"]))
    e = res["vibration_energy"]
    spm = int(res.metadata["steps_per_mesh"])
    n_cyc = (len(e) - 1) // spm
    per_cycle = e[1:1 + n_cyc * spm].reshape(n_cyc, spm).mean(axis=1) if n_cyc else e[:1]
    out["vibration_energy"] = {"mean": float(e.mean()), "max": float(e.max()),
                               "per_cycle_min": float(per_cycle.min()), "per_cycle_max": float(per_cycle.max())}
    out["frequencies"] = {"mesh_hz": fm, **shafts}
    return out


def run_case(model: PowerSplitModel, *, t_settle: float = 0.02, n_mesh_cycles: int = 64, steps_per_mesh: int = 64,
             quiet: bool = True) -> Results:
    """Simulate from the static solution and record ``n_mesh_cycles`` after ``t_settle`` [s]."""
    fm = model.mesh_frequency_hz()
    t_end = t_settle + n_mesh_cycles / fm
    return simulate(model, t_end, steps_per_mesh, record_from=t_settle, quiet=quiet)


def run_study(*, quick: bool = False, quiet: bool = True) -> dict:
    """All cases → {case: (results, metrics)}; ``quick`` shortens the runs (tests)."""
    out = {}
    for name, model in cases().items():
        if name == "runout":
            # shaft lines need a window of several G2 revolutions (8.12 Hz): 0.37 s = 3 revolutions; the
            # start-up transient of the lightly damped low modes (20–130 Hz) needs ~0.2 s to decay
            res = run_case(model, t_settle=0.2 if not quick else 0.01, n_mesh_cycles=600 if not quick else 64,
                           steps_per_mesh=32, quiet=quiet)
        else:
            res = run_case(model, t_settle=0.03 if not quick else 0.01, n_mesh_cycles=64 if not quick else 16,
                           steps_per_mesh=64, quiet=quiet)
        out[name] = (res, metrics(res, model))
    return out


def format_tables(m: dict) -> str:
    """Markdown tables of one case's metrics."""
    lines = ["| pair | half | F mean [N] | F static [N] | amplitude [N] | peak [N] | K_v | Γ | DTE amp. [µm] "
             "| DTE range [µm] | DTE mean [µm] | dominant DTE lines [Hz] |", "|" + "---|" * 12]
    for (p, h), v in m["mesh"].items():
        d = m["dte"][(p, h)]
        dom = ", ".join(f"{f:g} ({lab})" for f, lab in d["dominant"])
        lines.append(f"| {p} | {h} | {v['mean']:.0f} | {v['static']:.0f} | {v['amplitude']:.0f} | {v['peak']:.0f} "
                     f"| {v['K_v']:.3f} | {v['Gamma']:.3f} | {d['amplitude'] * 1e6:.3f} | {d['range'] * 1e6:.3f} "
                     f"| {d['mean'] * 1e6:.2f} | {dom} |")
    lines += ["", "| gear | half | static offset [µm] | max radial displacement [µm] | axis ratio | shape "
              "| bearing radial mean [N] | (F_x, F_y) [N] | radial amp. [N] | axial mean [N] | axial amp. [N] |",
              "|" + "---|" * 11]
    for (g, h), c in m["centre"].items():
        b = m["bearing"][(g, h)]
        lines.append(f"| {g} | {h} | {c['static_offset'] * 1e6:.2f} | {c['max_radial'] * 1e6:.3f} | {c['axis_ratio']:.2f} "
                     f"| {c['shape']} | {b['radial_mean']:.0f} | ({b['mean_x']:.0f}, {b['mean_y']:.0f}) "
                     f"| {b['radial_amplitude']:.1f} | {b['axial_mean']:.1f} | {b['axial_amplitude']:.1f} |")
    p, ev = m["power"], m["vibration_energy"]
    lines += ["", f"Power: input {p['input'] / 1e3:.3f} kW, G1 {p['G1'] / 1e3:.3f} kW, G5 {p['G5'] / 1e3:.3f} kW; "
              f"vibration energy (mean over a mesh cycle) {ev['per_cycle_min']:.3e} … {ev['per_cycle_max']:.3e} J, "
              f"overall mean {ev['mean']:.3e} J, instantaneous max {ev['max']:.3e} J"]
    for pair, pk in m["mesh_lines"].items():
        lines.append(f"Lines of mesh_force.{pair}.L [Hz, N]: " + ", ".join(f"{f:g} {a:g} ({lab})" for f, a, lab in pk))
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------- figures
def figure_dte(res: Results, n_cycles: int = 4):
    """DTE of every pair and half over a few mesh cycles → Figure."""
    import matplotlib.pyplot as plt

    fm = res.metadata["mesh_frequency_hz"]
    sel = res.time <= res.time[0] + n_cycles / fm
    fig, axes = plt.subplots(len(PAIRS), 1, sharex=True, figsize=(8, 8))
    for ax, p in zip(axes, PAIRS):
        for h in HALVES:
            ax.plot((res.time[sel] - res.time[0]) * 1e3, res[f"dte.{p}.{h}"][sel] * 1e6, label=h)
        ax.set_ylabel(f"DTE {p} [µm]")
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("time [ms]")
    return fig


def figure_orbits(res, sel=slice(None)):
    """Centre orbit (about its mean) of every gear half over the samples ``sel`` (default all) → Figure."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(GEARS), figsize=(15, 3.4))
    for ax, g in zip(axes, GEARS):
        for h in HALVES:
            x, y = res[f"centre.{g}.{h}.x"][sel], res[f"centre.{g}.{h}.y"][sel]
            ax.plot((x - x.mean()) * 1e6, (y - y.mean()) * 1e6, lw=0.6, label=h)
        ax.set_title(g)
        ax.set_aspect("equal", "datalim")
        ax.set_xlabel("x [µm]")
    axes[0].set_ylabel("y [µm]")
    axes[0].legend()
    return fig


def figure_spectrum(res: Results, channel: str = "mesh_force.G3-G4.R", fmax_hz: float = 3500.0):
    """Amplitude spectrum of one channel with the mesh line and shaft sidebands labelled → Figure."""
    from gearbox_mbs.post.signal import spectrum_figure

    spec = amplitude_spectrum(res[channel], _fs(res))
    peaks = find_peaks(spec, n_peaks=14, threshold_db=50.0, fmax_hz=fmax_hz)
    peaks = label_peaks(peaks, res.metadata["mesh_frequency_hz"], _shaft_lines(res), df_hz=spec.df_hz,
                        n_harmonics=3, n_sidebands=3)
    return spectrum_figure(spec, peaks, unit="N", title=channel, fmax_hz=fmax_hz, db=True)


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    print("natural frequencies (ideal) [Hz]:", np.round(natural_frequencies(cases()["ideal"]), 1))
    study = run_study(quiet=False)
    for case, (res, m) in study.items():
        print(f"\n## {case}  ({res.status}, {res.stats['steps']} steps, {res.stats['wall_time_s']:.1f} s)\n")
        print(format_tables(m))
    figure_dte(study["ideal"][0])
    figure_orbits(study["ideal"][0])
    figure_orbits(study["runout"][0])
    figure_spectrum(study["runout"][0])
    figure_spectrum(study["runout"][0], "dte.G1-G2.L")
    plt.show()
