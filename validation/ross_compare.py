"""Peer comparison with ROSS: natural frequencies and time responses of the reference rotors.

Runs our side (the general linear formulation, :mod:`gearbox_mbs.workflows.ross_reference`) in this environment and ROSS's side
(``validation/ross_side.py``) in the ROSS virtual environment through a subprocess, both from the one
parameter set :mod:`gearbox_mbs.catalog.gearboxes.ross_reference_rotor`, and prints markdown tables for
``validation/ross.md``.

Usage::

    PYTHONPATH=. python validation/ross_compare.py [--ross-python PATH] [--elements 40] [--single-elements 80]
        [--time-elements 20] [--cutoff-hz HZ] [--skip-time] [--skip-tvms] [--out-md FILE] [--out-json FILE]

``--ross-python``: the python of a ROSS venv (default: $ROSS_PYTHON, else the one
``validation/perf/ross_env.sh`` creates).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

from gearbox_mbs.io import save_bytes_atomic, save_figure_atomic, save_json_atomic  # noqa: E402
from gearbox_mbs.workflows import ross_reference as X  # noqa: E402
from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R  # noqa: E402


def ross_python(explicit: str | None = None) -> str:
    """Path of the python interpreter of a ROSS environment (created on demand)."""
    if explicit:
        return explicit
    if os.environ.get("ROSS_PYTHON"):
        return os.environ["ROSS_PYTHON"]
    out = subprocess.run(["bash", str(HERE / "perf" / "ross_env.sh")], check=True, capture_output=True, text=True)
    sys.stderr.write(out.stderr)
    return out.stdout.strip().splitlines()[-1]


def run_ross(spec: dict, cases: str, python: str | None = None, extra=()) -> dict:
    """Run ``ross_side.py`` on ``spec`` in the ROSS venv and return its JSON."""
    py = ross_python(python)
    with tempfile.TemporaryDirectory() as td:
        sp, op = Path(td) / "spec.json", Path(td) / "ross.json"
        sp.write_text(json.dumps(spec))
        cmd = [py, str(HERE / "ross_side.py"), "--spec", str(sp), "--out", str(op), "--cases", cases, *extra]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"ross_side.py failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
        return json.loads(op.read_text())


def mode_type(e: dict) -> str:
    """'lateral', 'torsional', 'axial' or 'lat+tors' from kinetic-energy shares."""
    k = max(e, key=e.get)
    if e[k] > 0.9:
        return k
    parts = [n[:4] for n, v in sorted(e.items(), key=lambda kv: -kv[1]) if v > 0.05]
    return "+".join(parts)


def modal_table(ours: dict, ross: dict, n: int) -> tuple[str, float]:
    """Markdown rows pairing modes in ascending order; returns (table, max |rel. diff|)."""
    rows = ["| # | ours [Hz] | ROSS [Hz] | diff [%] | type (ours / ROSS) |", "|---|---|---|---|---|"]
    worst = 0.0
    fo, fr = ours["f_hz"], ross["wn_hz"]
    for i in range(min(n, len(fo), len(fr))):
        d = 100 * (fo[i] / fr[i] - 1)
        worst = max(worst, abs(d))
        rows.append(f"| {i + 1} | {fo[i]:.3f} | {fr[i]:.3f} | {d:+.3f} | {mode_type(ours['energy'][i])} / "
                    f"{mode_type(ross['energy'][i])} |")
    return "\n".join(rows), worst


def compare_modal(args, spec, ross) -> tuple[list[str], dict]:
    out, summary = [], {}
    rot = R.geared_rotor(args.elements)
    rm = ross["modal"]
    key = f"geared_{args.ross_modal_elements}"
    for s in rm[key]["speeds"]:
        ours = X.geared_frequencies(rot, s["speed_rpm"], args.n_modes)
        tab, worst = modal_table(ours, s, args.n_modes)
        out.append(f"\n### Geared rotor at {s['speed_rpm']:.0f} rpm — ours {args.elements} linear FE elements per "
                   f"shaft ({ours['n_dof']} DOF), ROSS {args.ross_modal_elements} Timoshenko elements per shaft "
                   f"({rm[key]['ndof']} DOF)\n\n{tab}\n\nmax |diff| = {worst:.3f} %")
        summary[f"geared_{s['speed_rpm']:.0f}rpm"] = worst
    sh = R.single_shaft(args.single_elements)
    ours = X.single_frequencies(sh, args.n_modes)
    key = f"single_{args.ross_single_elements}"
    s = rm[key]["speeds"][0]
    tab, worst = modal_table(ours, s, args.n_modes)
    out.append(f"\n### Single shaft Ø 0.30 × 2.0 m on 1e9 N/m bearings, 0 rpm — ours {args.single_elements} "
               f"elements, ROSS {args.ross_single_elements} elements\n\n{tab}\n\nmax |diff| = {worst:.3f} %")
    summary["single"] = worst
    return out, summary


def compare_time(args, spec, ross) -> tuple[list[str], dict]:
    out, summary = [], {}
    series = {}
    case = R.time_case()
    rot = R.geared_rotor(args.time_elements)
    for kind in ("const", "tvms"):
        if kind not in ross.get("time", {}):
            continue
        r = ross["time"][kind]
        kw = {}
        if kind == "tvms":
            kw = dict(stiffness_table=X.tvms_table(r["tvms_theta"], r["tvms_k"]),
                      gears=tuple((gg["mass"], gg["Id"], gg["Ip"]) for gg in r["gears"]))
        cutoff = X.CUTOFF_HZ[kind] if args.cutoff_hz is None else (None if args.cutoff_hz <= 0 else args.cutoff_hz)
        model = X.case_model(rot, case, r["dt"], cutoff_hz=cutoff, **kw)
        li = X.time_response(rot, case, r["dt"], model=model)
        npl = X.newmark_time_response(rot, case, r["dt"], model=model)
        rows = ["| channel | ours RMS [m] | ROSS RMS [m] | ours − ROSS [%] |", "|---|---|---|---|"]
        worst = 0.0
        two_ways = 0.0                   # Exudyn vs the numpy Newmark of the same matrices
        for ch in X.CHANNELS:
            b, c = li["rms"][ch], r["rms"][ch]
            d = 100 * (b / c - 1)
            worst = max(worst, abs(d))
            x, y = li["channels"][ch], npl["channels"][ch]
            two_ways = max(two_ways, float(np.max(np.abs(x - y)) / np.max(np.abs(y))))
            rows.append(f"| {ch} | {b:.5g} | {c:.5g} | {d:+.2f} |")
        label = "constant mesh stiffness 1e9 N/m" if kind == "const" else \
            f"ROSS TVMS (mean {r['mesh_stiffness_mean']:.4g} N/m), gears from geometry"
        red = "full FE system" if cutoff is None else f"condensed at {cutoff:g} Hz"
        out.append(f"\n### Time response, {label}, Δt = {r['dt']:g} s, {r['t_end']:g} s, RMS over "
                   f"t ≥ {case.steady_start} s — ours {args.time_elements} elements/shaft, {red} ({li['n_coordinates']} "
                   f"coordinates, {li['status']}), ROSS {r['ndof']} DOF\n\n" + "\n".join(rows) +
                   f"\n\nOurs (Exudyn Newmark) vs the numpy Newmark of the same matrices: max sample difference "
                   f"{two_ways:.1e} of the channel's peak. Wall time (this run, not the benchmark): ours "
                   f"{li['wall_s']:.2f} s ({li['newton_per_step']:.2f} Newton iterations per step), numpy "
                   f"{npl['wall_s']:.2f} s, ROSS {r['wall_s']:.2f} s (the first ROSS run of a process includes numba "
                   f"compilation)")
        summary[kind] = dict(worst_rms_diff_pct=worst, exudyn_vs_numpy=two_ways)
        series[kind] = dict(ross=r.get("series"), ours=li)
    if args.figure:
        save_figure_atomic(time_figure(series, case, ross_label=f"ROSS {ross['ross_version']}"), args.figure)
        out.append(f"\nFigure: `{args.figure}`")
    return out, summary


def time_figure(series: dict, case, window_s: float = 0.02, ross_label: str = "ROSS"):
    """Mesh deflection and gear-1 y over the last ``window_s`` [s]: ROSS (legend ``ross_label``, e.g. with
    its version) and ours."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = [k for k in ("const", "tvms") if k in series]
    fig, axes = plt.subplots(2, len(kinds), figsize=(6.2 * len(kinds), 6.4), squeeze=False)
    titles = {"const": "constant mesh stiffness", "tvms": "ROSS TVMS"}
    for j, kind in enumerate(kinds):
        d = series[kind]
        for i, (ch, label) in enumerate((("mesh_deflection", "mesh deflection δ [µm]"), ("gear1.y", "gear 1 y [µm]"))):
            ax = axes[i, j]
            for name, res, style in (("ours", d["ours"], dict(color="C0", lw=1.6)),
                                     (ross_label, d["ross"], dict(color="C3", lw=1.0, ls="--"))):
                if res is None:
                    continue
                t = np.asarray(res["time"])
                y = np.asarray(res["channels"][ch] if "channels" in res else res[ch])
                w = t >= t[-1] - window_s
                ax.plot(t[w], 1e6 * y[w], label=name, **style)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"{titles[kind]}, {case.speed_rpm:g} rpm")
            else:
                ax.set_xlabel("time [s]")
        axes[0, j].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="gearbox_mbs vs ROSS: modal and time-response comparison")
    ap.add_argument("--ross-python", default=None)
    ap.add_argument("--elements", type=int, default=40, help="our beam elements per shaft (modal)")
    ap.add_argument("--single-elements", type=int, default=80, help="our elements of the single shaft")
    ap.add_argument("--ross-modal-elements", type=int, default=40)
    ap.add_argument("--ross-single-elements", type=int, default=80)
    ap.add_argument("--time-elements", type=int, default=20, help="our elements per shaft (time response)")
    ap.add_argument("--n-modes", type=int, default=16)
    ap.add_argument("--cutoff-hz", type=float, default=None, help="condensation cut-off of ours in the time "
                    "responses [Hz] (≤ 0: the full FE system; default ross_reference.CUTOFF_HZ of the case)")
    ap.add_argument("--skip-time", action="store_true")
    ap.add_argument("--skip-tvms", action="store_true")
    ap.add_argument("--out-md", default=None)
    ap.add_argument("--out-json", default=None)
    ap.add_argument("--figure", default=None, help="PNG of the time responses (ours vs ROSS), e.g. "
                    "validation/figures/ross_time_response.png")
    args = ap.parse_args(argv)
    spec = R.ross_spec(modal_elements=sorted({10, args.ross_modal_elements}),
                       single_elements=sorted({20, args.ross_single_elements}), n_modes=args.n_modes)
    cases = "modal" + ("" if args.skip_time else ",const" + ("" if args.skip_tvms else ",tvms"))
    ross = run_ross(spec, cases, args.ross_python)
    lines = [f"ROSS {ross['ross_version']} (python {ross['python']}, numpy {ross['numpy']})"]
    if not ross.get("support", {}).get("mesh_damping_ratio", True):
        lines.append(f"**Note:** ROSS {ross['ross_version']} has no mesh damping; its time responses lack it.")
    mod, s1 = compare_modal(args, spec, ross)
    lines += mod
    s2 = {}
    if not args.skip_time:
        tl, s2 = compare_time(args, spec, ross)
        lines += tl
    text = "\n".join(lines)
    print(text)
    if args.out_md:
        save_bytes_atomic(args.out_md, (text + "\n").encode())
    if args.out_json:
        save_json_atomic(args.out_json, dict(modal=s1, time=s2, ross_version=ross["ross_version"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
