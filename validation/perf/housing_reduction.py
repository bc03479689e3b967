"""Benchmark: first Craig–Bampton reduction of a housing mesh against one shift-invert ``eigsh`` of its K, M.

In one run, interleaved per round (A B C D, A B C D, …: the 2-core machine is shared, so all see the same
load), on the base- and seat-clamped stiffness K_ii and mass M_ii of the mesh — the eigenproblem inside
the reduction:

A. ``scipy.sparse.linalg.eigsh(K_ii, k=modes, M=M_ii, sigma=0)`` as SciPy does it (SuperLU, COLAMD): the
   baseline of the target "reduction ≤ 1.5× one shift-invert eigsh";
B. the same Lanczos with the factorisation the reduction uses (``craig_bampton.eigsh_spd``);
C. the new reduction, ``reduce_housing(..., solver=…)`` with no cache, as on first use: quadratic
   nodes, FE assembly, one factorisation, fixed-interface and static modes, FFRF terms;
   (B and C once per solver of ``--solver``, e.g. ``pardiso,cholmod``, to compare solvers under one load)
D. the old reduction, ``solver="exudyn"`` (``exudyn.FEM``: SuperLU twice, Python loops over nodes).

A and D are slow on large meshes (≈ 15 min for the 61k-node tet10 housing), so they run in the first
``--old-rounds`` rounds only. Afterwards: the cached reload (``load_housing`` end to end: mesh read, hash,
npz). Prints wall and CPU seconds per item, medians, ratios, the phases of the new path, the agreement of
new and old reduced frequencies, and ``uptime`` before and after.

    PYTHONPATH=. python validation/perf/housing_reduction.py --mesh coarse --element tet10 [--rounds 3]
    PYTHONPATH=. python validation/perf/housing_reduction.py --mesh full --element tet10 --rounds 2 --old-rounds 1
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from bench import timed, uptime  # noqa: E402  (validation/perf/bench.py, beside this script)


def clamped_interior(mesh, K, M, names):
    """K_ii, M_ii: the DOFs of the nodes in no interface set (as the reduction builds them)."""
    import numpy as np
    nodes = np.concatenate([mesh.node_sets[n] for n in names])
    inner = np.ones(K.shape[0], dtype=bool)
    inner[(3 * nodes[:, None] + np.arange(3)).ravel()] = False
    i = np.flatnonzero(inner)
    return K[i][:, i].tocsc(), M[i][:, i].tocsc()


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="coarse", help="coarse, full or a mesh file")
    p.add_argument("--element", default="tet10", choices=("tet4", "tet10"))
    p.add_argument("--modes", type=int, default=30)
    p.add_argument("--rounds", type=int, default=2, help="rounds of B and C")
    p.add_argument("--old-rounds", type=int, default=1, help="rounds that also run A and D (0: never)")
    p.add_argument("--solver", default="auto",
                   help="comma-separated solvers of the new path (auto, pardiso, cholmod, superlu); ratios of the first")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)

    import numpy as np
    from scipy.sparse.linalg import eigsh

    from gearbox_mbs.fem import craig_bampton as cb
    from gearbox_mbs.fem import housing as fh
    from gearbox_mbs.fem.mesh import BASE_NAME, SEAT_NAMES, to_quadratic_mesh
    from gearbox_mbs.fem.tet_fe import stiffness_mass

    load_before = uptime()
    mesh = fh.load_tet_mesh(a.mesh)                 # generates the full mesh on first use (not timed)
    fe_mesh = to_quadratic_mesh(mesh) if a.element == "tet10" else mesh
    (K, M), t_fe, _ = timed(lambda: stiffness_mass(fe_mesh.points, fe_mesh.tets))
    Kii, Mii = clamped_interior(fe_mesh, K, M, (BASE_NAME, *SEAT_NAMES))
    solvers = [cb.resolve_solver(s.strip()) for s in a.solver.split(",")]
    solver = solvers[0]
    print(f"# {a.mesh} {a.element}: {fe_mesh.n_nodes:,} nodes, {3 * fe_mesh.n_nodes:,} DOF, K_ii {Kii.shape[0]:,}; "
          f"new path solvers {solvers}; {a.modes} modes\n# before: {load_before}", flush=True)

    rows = {"A_eigsh_scipy": []}
    for s in solvers:
        rows.update({f"B_eigsh_fast[{s}]": [], f"C_reduction_new[{s}]": []})
    rows["D_reduction_old"] = []
    phases, n_solves, new, old = {s: [] for s in solvers}, None, None, None
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(max(a.rounds, a.old_rounds)):
            runs = []
            if r < a.old_rounds:
                runs.append(("A_eigsh_scipy", lambda: eigsh(Kii, k=a.modes, M=Mii, sigma=0.0, which="LM")))
            for s in solvers if r < a.rounds else ():
                runs.append((f"B_eigsh_fast[{s}]", lambda s=s: cb.eigsh_spd(Kii, Mii, a.modes, solver=s)))
                # the first new reduction fills the cache read below
                cache = tmp if r == 0 and s == solver else None
                runs.append((f"C_reduction_new[{s}]", lambda s=s, cache=cache: cb.reduce_housing(
                    mesh, n_modes=a.modes, cache_dir=cache, use_cache=False, element=a.element, solver=s)))
            if r < a.old_rounds:
                runs.append(("D_reduction_old", lambda: cb.reduce_housing(
                    mesh, n_modes=a.modes, cache_dir=None, element=a.element, solver="exudyn")))
            for name, f in runs:
                out, wall, cpu = timed(f)
                rows[name].append((wall, cpu))
                if name.startswith("C_"):
                    new, n_solves = out, out.extra["n_solves"]
                    phases[out.extra["solver"]].append(out.extra["phase_s"])
                if name == "D_reduction_old":
                    old = out
                print(f"round {r + 1} {name:<26} {wall:8.2f} s wall {cpu:8.2f} s CPU", flush=True)
        cached, t_cached, _ = timed(lambda: fh.load_housing(a.mesh, n_modes=a.modes, cache_dir=tmp,
                                                            element=a.element))
        assert cached.cached
    load_after = uptime()

    med = {k: statistics.median(w for w, _ in v) for k, v in rows.items() if v}
    out = {"mesh": a.mesh, "element": a.element, "n_nodes": fe_mesh.n_nodes, "n_dof": 3 * fe_mesh.n_nodes,
           "n_dof_interior": int(Kii.shape[0]), "n_modes": a.modes, "solver": solver, "fe_assembly_s": t_fe,
           "runs": {k: [[round(w, 3), round(c, 3)] for w, c in v] for k, v in rows.items()},
           "median_wall_s": med, "new_phases_s": phases, "lanczos_solves": n_solves,
           "load_housing_cached_s": t_cached, "uptime_before": load_before, "uptime_after": load_after}
    c = med[f"C_reduction_new[{solver}]"]
    if "A_eigsh_scipy" in med:
        out["new_over_eigsh_scipy"] = c / med["A_eigsh_scipy"]
    out["new_over_eigsh_fast"] = c / med[f"B_eigsh_fast[{solver}]"]
    if old is not None:
        out["old_over_new"] = med["D_reduction_old"] / c
        out["f_reduced_max_rel_diff_new_old"] = float(np.max(np.abs(new.f_reduced_hz / old.f_reduced_hz - 1)))
    out["f_reduced_hz_1_3"] = [float(v) for v in new.f_reduced_hz[:3]]
    if a.json:
        print(json.dumps(out))
        return out
    print(f"# after:  {load_after}")
    for k, v in med.items():
        print(f"median {k:<26} {v:8.2f} s wall")
    for k in ("new_over_eigsh_scipy", "new_over_eigsh_fast", "old_over_new", "f_reduced_max_rel_diff_new_old"):
        if k in out:
            print(f"{k:<32} {out[k]:.3g}")
    for s, runs in phases.items():
        print(f"new path phases [s], {s}: " + "; ".join(", ".join(f"{n} {t:.1f}" for n, t in ph.items()) for ph in runs))
    print(f"Lanczos solves {n_solves}; FE assembly alone {t_fe:.2f} s; cached load_housing {t_cached:.2f} s; "
          f"first frequencies {out['f_reduced_hz_1_3']} Hz")
    return out


if __name__ == "__main__":
    main()
