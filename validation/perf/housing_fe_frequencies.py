"""Benchmark: the full-FE housing frequencies of ``gearbox-mbs housing`` (base clamped, seats rigid), SciPy's
``eigsh`` against :func:`gearbox_mbs.fem.housing.full_fe_frequencies` (``craig_bampton.eigsh_spd``).

In one run, interleaved per round (A B, A B, …: the 2-core machine is shared, so both see the same load), on
the same FE matrices K, M of the mesh (assembled once, not timed in A or B):

A. ``scipy.sparse.linalg.eigsh(Tᵀ K T, k=n, M=Tᵀ M T, sigma=0)`` — the previous code (SuperLU with SciPy's
   COLAMD ordering inside ``eigsh``);
B. ``full_fe_frequencies(mesh, n, matrices=(K, M))`` — the same RBE2 transformation and shift-invert Lanczos
   with the factorisation of the Craig–Bampton reduction (PARDISO, CHOLMOD, else SuperLU, symmetric ordering).

Prints wall and CPU seconds per item and round, the medians and their ratio A ÷ B, the largest relative
difference of the frequencies, and ``uptime`` before, between the rounds and after.

    PYTHONPATH=. python validation/perf/housing_fe_frequencies.py --mesh coarse --element tet10 [--rounds 2]
    PYTHONPATH=. python validation/perf/housing_fe_frequencies.py --mesh full --element tet10 --rounds 1
"""

from __future__ import annotations

import argparse
import json
import statistics

import numpy as np

from gearbox_mbs.fem.craig_bampton import resolve_solver
from gearbox_mbs.fem.housing import full_fe_frequencies, load_tet_mesh, rbe2_transformation, SMALL_FE_DOF
from gearbox_mbs.fem.mesh import BASE_NAME, SEAT_NAMES, surface_node_weights, to_quadratic_mesh
from gearbox_mbs.fem.tet_fe import stiffness_mass
from gearbox_mbs.inputs.material import SEED002_STEEL
from bench import timed, uptime  # noqa: E402  (validation/perf/bench.py, beside this script)


def scipy_frequencies(mesh, n: int, K, M, centres) -> np.ndarray:
    """The previous ``full_fe_frequencies``: SciPy's eigsh (its own SuperLU factorisation) [Hz]."""
    from scipy.sparse.linalg import eigsh
    T, _ = rbe2_transformation(mesh, BASE_NAME, SEAT_NAMES, centres)
    Kc, Mc = T.T @ K @ T, T.T @ M @ T
    lam = eigsh(Kc.tocsc(), k=n, M=Mc.tocsc(), sigma=0.0, which="LM", return_eigenvectors=False)
    return np.sqrt(np.clip(np.sort(lam), 0, None)) / (2 * np.pi)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="coarse", help="coarse, full or a mesh file")
    p.add_argument("--element", default="tet10", choices=("tet4", "tet10"))
    p.add_argument("--n-freq", type=int, default=10, help="frequencies (as `gearbox-mbs housing`, default 10)")
    p.add_argument("--rounds", type=int, default=2, help="rounds of A B (default 2)")
    p.add_argument("--solver", default="auto", help="factorisation of B: auto, pardiso, cholmod, superlu")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object at the end")
    args = p.parse_args(argv)

    out = {"uptime": [uptime()], "mesh": args.mesh, "element": args.element}
    mesh = load_tet_mesh(args.mesh)
    if args.element == "tet10":
        mesh = to_quadratic_mesh(mesh)
    n_constrained = rbe2_transformation(mesh, BASE_NAME, SEAT_NAMES)[0].shape[1]
    # the factorisation B uses (full_fe_frequencies: SuperLU below SMALL_FE_DOF when "auto")
    out["solver"] = ("superlu" if args.solver == "auto" and n_constrained < SMALL_FE_DOF
                     else resolve_solver(args.solver))
    (K, M), fe_s, _ = timed(lambda: stiffness_mass(mesh.points, mesh.tets, SEED002_STEEL))
    centres = {s: surface_node_weights(mesh, mesh.node_sets[s]) @ mesh.points[mesh.node_sets[s]] for s in SEAT_NAMES}
    out.update(n_nodes=int(mesh.n_nodes), n_dof=int(3 * mesh.n_nodes), fe_matrices_s=fe_s)
    print(f"{args.mesh} {args.element}: {mesh.n_nodes} nodes, {3 * mesh.n_nodes} DOF; FE matrices {fe_s:.1f} s; "
          f"B solver {out['solver']}; {out['uptime'][0]}", flush=True)
    rows = {"A": [], "B": []}
    freqs = {}
    for r in range(args.rounds):
        for item, f in (("A", lambda: scipy_frequencies(mesh, args.n_freq, K, M, centres)),
                        ("B", lambda: full_fe_frequencies(mesh, args.n_freq, SEED002_STEEL, matrices=(K, M),
                                                          centres=centres, solver=args.solver))):
            val, wall, cpu = timed(f)
            freqs[item] = val
            rows[item].append((wall, cpu))
            print(f"round {r + 1} {item}: wall {wall:7.1f} s  CPU {cpu:7.1f} s", flush=True)
        out["uptime"].append(uptime())
        print(out["uptime"][-1], flush=True)
    med = {k: statistics.median(w for w, _ in v) for k, v in rows.items()}
    diff = float(np.max(np.abs(freqs["B"] / freqs["A"] - 1)))
    out.update(rounds={k: [dict(wall_s=w, cpu_s=c) for w, c in v] for k, v in rows.items()},
               median_wall_s=med, speedup=med["A"] / med["B"], max_rel_diff=diff,
               f_hz=[float(v) for v in freqs["B"]])
    print(f"medians: A (SciPy eigsh) {med['A']:.1f} s, B (eigsh_spd, {out['solver']}) {med['B']:.1f} s, "
          f"A / B = {out['speedup']:.1f}; frequencies max |B/A − 1| = {diff:.1e}")
    print("f [Hz]:", ", ".join(f"{v:.2f}" for v in freqs["B"]))
    if args.json:
        print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
