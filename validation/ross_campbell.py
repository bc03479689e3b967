"""Campbell diagram of the ROSS reference geared rotor: ours (the general linear model: M, K and the gyroscopic
matrix per speed) and ROSS 3.1.0 (``run_modal`` at each speed), 40 elements per shaft in both codes.

Extends the two-speed frequency tables of ``validation/ross.md`` (0 and 3000 rpm) to a speed range, so the
gyroscopic splitting of the whirl pairs is compared along the whole branch, not at one point. Prints the
largest relative difference per speed over the first ``--n-modes`` modes (paired in ascending order) and
writes the figure.

Usage::

    ROSS_PYTHON=ross-venv/bin/python python validation/ross_campbell.py \\
        [--speeds 0,1500,...] [--n-modes 12] [--figure validation/figures/ross_campbell.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from gearbox_mbs.io import save_figure_atomic  # noqa: E402
from gearbox_mbs.workflows import ross_reference as X  # noqa: E402
from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R  # noqa: E402
from ross_compare import run_ross  # noqa: E402

DEFAULT_SPEEDS = "0,1500,3000,4500,6000,7500,9000,10500,12000"


def figure(speeds, ours, ross, n_teeth1: int, version: str):
    """Frequencies against speed: ours as lines, ROSS as markers, with the 1× and mesh-order lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for j in range(ours.shape[1]):
        ax.plot(speeds, ours[:, j], color="C0", lw=1.2, label="ours" if j == 0 else None)
        ax.plot(speeds, ross[:, j], ls="none", marker="o", mfc="none", color="C3", ms=5,
                label=f"ROSS {version}" if j == 0 else None)
    sp = np.linspace(0, max(speeds), 50)
    ax.plot(sp, sp / 60, color="0.4", ls="--", lw=0.8, label="1× shaft 1")
    top = np.nanmax(ours) * 1.05
    gm = sp / 60 * n_teeth1
    w = gm <= top
    ax.plot(sp[w], gm[w], color="0.4", ls=":", lw=0.8, label=f"mesh frequency ({n_teeth1}×)")
    ax.set_xlabel("shaft 1 speed [rpm]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_ylim(0, top)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(0.01, 0.72), framealpha=0.9)
    ax.set_title("Campbell diagram, geared reference rotor (40 elements per shaft)")
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Campbell diagram: gearbox_mbs vs ROSS")
    ap.add_argument("--speeds", default=DEFAULT_SPEEDS, help="shaft-1 speeds [rpm], comma-separated")
    ap.add_argument("--n-modes", type=int, default=12)
    ap.add_argument("--elements", type=int, default=40, help="elements per shaft (both codes)")
    ap.add_argument("--ross-python", default=None)
    ap.add_argument("--figure", default=None)
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    spec = R.ross_spec(modal_elements=[args.elements], single_elements=[20], n_modes=args.n_modes,
                       speeds_rpm=speeds)
    ross = run_ross(spec, "modal", args.ross_python)
    rs = ross["modal"][f"geared_{args.elements}"]["speeds"]
    rf = np.array([s["wn_hz"][:args.n_modes] for s in rs])
    ours = X.campbell(R.geared_rotor(args.elements), speeds, args.n_modes)
    print(f"ROSS {ross['ross_version']}; ours {args.elements} linear FE elements per shaft, ROSS {args.elements} "
          f"Timoshenko elements per shaft; first {args.n_modes} modes paired in ascending order")
    print("| speed [rpm] | max |diff| [%] | mode of the max | ours / ROSS there [Hz] |")
    print("|---|---|---|---|")
    worst = 0.0
    for i, sp in enumerate(speeds):
        d = 100 * (ours[i] / rf[i] - 1)
        j = int(np.nanargmax(np.abs(d)))
        worst = max(worst, abs(d[j]))
        print(f"| {sp:.0f} | {abs(d[j]):.3f} | {j + 1} | {ours[i, j]:.3f} / {rf[i, j]:.3f} |")
    print(f"max over all speeds: {worst:.3f} %")
    if args.figure:
        save_figure_atomic(figure(speeds, ours, rf, R.geared_rotor().gear1.teeth, ross["ross_version"]), args.figure)
        print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
