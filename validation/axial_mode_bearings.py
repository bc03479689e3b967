"""Numbers and figures of validation/axial_mode_bearings.md: the axial mode of the seed 002/003 gearbox
against the fixed bearing's axial stiffness (modes of the linearised model, cheap) and time runs with the
stiffness that puts the mode at the seed's 26.91 Hz.

    python validation/axial_mode_bearings.py modes   [--housing rigid|coarse] [--set nominal|palmgren] [--attachment node|face|face_hub]
    python validation/axial_mode_bearings.py time    K_AXIAL_N_PER_M  OUT.npz [node|face|face_hub]   (default face_hub)
    python validation/axial_mode_bearings.py figure  SWEEP.json [SWEEP.json ...]   (→ validation/figures/axial_mode_sweep.png)
    python validation/axial_mode_bearings.py lines   OUT.npz                        (26.91 Hz amplitude per window)

Coarse level (shafts 20/21 elements, 20 slices per half), 600 rpm, 560 kN·m, the study's housing (coarse
tet10, ζ = 2 % per mode) unless --housing rigid.
"""

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.fem.housing import load_housing
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.frequency.modes import modes_at
from gearbox_mbs.post import signal as sig
from gearbox_mbs.post.results import Results
from gearbox_mbs.simulation import Simulation

K_AXIAL = [0.1e9, 0.15e9, 0.2e9, 0.25e9, 0.3e9, 0.325e9, 0.4e9, 0.6e9, 1.0e9, 2.4e9]
HERE = Path(__file__).resolve().parent


def modes(housing="coarse", stiffness_set="nominal", attachment="face_hub"):
    sc = load_scenario("baseline").scenario("coarse")
    h = None if housing == "rigid" else load_housing(housing, element="tet10")
    out = []
    for ka in K_AXIAL:
        gb = seed.with_attachment(seed.gearbox(input_elements=20, output_elements=21, slices_per_half=20,
                                               bearing_stiffness=stiffness_set, axial_stiffness=ka), attachment)
        md = modes_at(loaded_state(linear_model(gb, sc, housing=h), points_per_cycle=32), None, 12)
        kin, strain = md.shares("kinetic"), md.shares("strain")
        ax = [k["shaft:input/axial"] + k["shaft:output/axial"] for k in kin]
        j = int(np.argmax(ax))
        out.append(dict(k_axial=ka, f_hz=float(md.f_hz[j]), zeta=float(md.damping_ratio[j]),
                        axial_kinetic=float(ax[j]), strain_fixed_axial=float(strain[j]["bearing:input-fixed/axial"])))
        print(json.dumps(out[-1]), flush=True)
    return dict(housing=housing, stiffness_set=stiffness_set, attachment=attachment, points=out)


def time_run(k_axial, out_path, attachment="face_hub", case="eccentricity_0p2mm"):
    mod = load_scenario(case)
    gb, sc = seed.with_attachment(mod.gearbox("coarse"), attachment), mod.scenario("coarse")
    b0 = dataclasses.replace(gb.bearings[0], axial_stiffness=float(k_axial))
    assert gb.bearings[0].kind == "fixed"
    gb = dataclasses.replace(gb, bearings=(b0, *gb.bearings[1:]))
    res = Simulation(gb, sc, housing="coarse", quiet=True).run()
    res.metadata["k_axial"] = float(k_axial)
    res.metadata["gear_attachment"] = attachment
    res.save(out_path)
    return res


def lines(path):
    """Mesh force (half L) per window: the strongest peak in 15–50 Hz (frequency [Hz], amplitude [N]) and
    the strongest peak in 5–10 Hz (the f_out = 7.81 Hz line), with the bin spacing Δf [Hz]."""
    res = Results.load(path)
    fs = 1 / (res.time[1] - res.time[0])
    x = np.asarray(res["mesh_force.pinion-gear.L"])
    t = np.asarray(res.time)
    out = {}
    for name, (a, b) in {"0-1.5 s (whole record)": (0.0, 1.5), "0.3-1.5 s (steady window)": (0.3, 1.5),
                         "0.3-0.9 s": (0.3, 0.9), "0.9-1.5 s": (0.9, 1.5)}.items():
        sp = sig.amplitude_spectrum(x[(t >= a) & (t < b)], fs)
        row = {"df_hz": sp.df_hz}
        for key, (lo, hi) in (("mode", (15.0, 50.0)), ("f_out", (5.0, 10.0))):
            pk = sig.find_peaks(sp, n_peaks=3, fmin_hz=lo, fmax_hz=hi)
            p = max(pk, key=lambda q: q.amplitude) if pk else None
            row[key] = (round(p.frequency_hz, 2), round(p.amplitude, 1)) if p else None
        out[name] = row
    return out


def figure(paths):
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 4.8), layout="constrained")
    ax = fig.subplots()
    for p in paths:
        d = json.loads(Path(p).read_text())
        k = [q["k_axial"] for q in d["points"]]
        ax.semilogx(k, [q["f_hz"] for q in d["points"]], "o-",
                    label=f"housing {d['housing']}, bearing set {d['stiffness_set']!r} (radial), "
                          f"attachment {d.get('attachment', 'node')}")
    ax.axhline(26.91, color="k", ls="--", lw=1, label="seed's 26.91 Hz")
    for kk, lbl in ((0.6e9, "nominal 0.6 GN/m"), (seed.bearing_stiffnesses("palmgren")[2], "Palmgren 23068: 0.325 GN/m")):
        ax.axvline(kk, color="0.5", ls=":", lw=1)
        ax.text(kk, 0.97, " " + lbl, rotation=90, fontsize=8, va="top", ha="left", transform=ax.get_xaxis_transform())
    ax.set_xlabel("axial stiffness of the fixed input bearing [N/m]")
    ax.set_ylabel("axial (shuttle) mode [Hz]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="lower right")
    out = HERE / "figures" / "axial_mode_sweep.png"
    fig.savefig(out, dpi=130)
    return out


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "modes":
        args = dict(zip(sys.argv[2::2], sys.argv[3::2]))
        r = modes(args.get("--housing", "coarse"), args.get("--set", "nominal"), args.get("--attachment", "face_hub"))
        print(json.dumps(r))
    elif cmd == "time":
        time_run(float(sys.argv[2]), sys.argv[3], *sys.argv[4:5])
    elif cmd == "figure":
        print(figure(sys.argv[2:]))
    elif cmd == "lines":
        for k, v in lines(sys.argv[2]).items():
            print(k, v)
