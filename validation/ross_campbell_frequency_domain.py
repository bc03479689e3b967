"""Campbell diagram of the ROSS reference geared rotor through the frequency-domain code against ROSS 3.1.0.

Ours: :func:`gearbox_mbs.workflows.ross_reference.campbell_diagram` — the general linear model of the geared
train (mesh of law 'linear', no torque), its unloaded state (``frequency.linearisation.loaded_state``) and
``frequency.campbell.campbell`` (modes followed by their shapes); ROSS: ``run_modal`` at each speed
(``validation/ross_side.py`` in the ROSS environment). 40 elements per shaft in both codes. At each speed the
first ``--n-modes`` frequencies of both are sorted and paired in ascending order (as ``ross_campbell.py``);
also printed: the largest difference against ``ross_reference.campbell`` (the model's own matrices without a
static state, the path of ``validation/ross.md``'s tables) and ROSS's frequencies per speed (the reference
values of ``tests/frequency/test_campbell.py``).

Usage::

    ROSS_PYTHON=ross-venv/bin/python python validation/ross_campbell_frequency_domain.py \\
        [--speeds 0,3000,6000,9000,12000] [--n-modes 16]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R  # noqa: E402
from gearbox_mbs.workflows import ross_reference as X  # noqa: E402
from ross_compare import run_ross  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", default="0,1500,3000,4500,6000,7500,9000,10500,12000", help="shaft-1 speeds [rpm]")
    ap.add_argument("--n-modes", type=int, default=16)
    ap.add_argument("--elements", type=int, default=40, help="elements per shaft (both codes)")
    ap.add_argument("--ross-python", default=None)
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    n = args.n_modes
    spec = R.ross_spec(modal_elements=[args.elements], single_elements=[20], n_modes=n, speeds_rpm=speeds)
    # ross_side.py reads the shear modulus, a property of Material that asdict() in ross_spec leaves out
    spec["material"].setdefault("shear_modulus", R.geared_rotor().material.shear_modulus)
    ross = run_ross(spec, "modal", args.ross_python)
    rf = np.array([s["wn_hz"][:n] for s in ross["modal"][f"geared_{args.elements}"]["speeds"]])
    cb = X.campbell_diagram(R.geared_rotor(args.elements), speeds, n)
    ours = np.sort(cb.f_hz, axis=1)
    direct = X.campbell(R.geared_rotor(args.elements), speeds, n)
    print(f"ROSS {ross['ross_version']}; ours frequency.campbell, {args.elements} elements per shaft in both; "
          f"first {n} modes paired in ascending order")
    print("| speed [rpm] | max |diff| [%] | mode of the max | ours / ROSS there [Hz] | vs ross_reference.campbell |")
    print("|---|---|---|---|---|")
    worst = 0.0
    for i, sp in enumerate(speeds):
        d = 100 * (ours[i] / rf[i] - 1)
        j = int(np.nanargmax(np.abs(d)))
        worst = max(worst, abs(d[j]))
        dd = float(np.nanmax(np.abs(ours[i] / direct[i] - 1)))
        print(f"| {sp:.0f} | {abs(d[j]):.3f} | {j + 1} | {ours[i, j]:.3f} / {rf[i, j]:.3f} | {dd:.1e} |")
    print(f"max over all speeds: {worst:.3f} %")
    print("crossings below 1500 Hz:", [(c["excitation"], round(c["speed_rpm"], 1), round(c["f_hz"], 2))
                                       for c in cb.crossings if c["f_hz"] < 1500][:12])
    print("ROSS frequencies [Hz] per speed:")
    for sp, row in zip(speeds, rf):
        print(f"  {sp:.0f}: ({', '.join(f'{v:.3f}' for v in row)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
