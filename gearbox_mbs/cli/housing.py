"""``gearbox-mbs housing``: housing mesh → FE → Craig–Bampton reduction; full vs reduced frequencies.

JSON (``--json``): ``n_nodes, n_tets, f_full_hz, f_reduced_hz`` (first 10 elastic modes each, base clamped,
seats rigid), ``reduction_s``, ``cached`` (+ ``load_s, n_modes, n_static, mass_kg, mesh, cache_file`` and,
when asked, ``vtu``/``png`` paths).
"""

from __future__ import annotations

import argparse

from gearbox_mbs.cli.run import add_cache_dir_argument
from gearbox_mbs.errors import check_int, check_real


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mesh", default="coarse",
                        help="coarse (committed, ≤ 2,000 nodes), full (generated, ≈ 10k nodes) or a mesh FILE "
                             "readable by meshio (.msh/.vtu/.inp) with named seat and base node sets")
    parser.add_argument("--modes", type=int, default=30, help="fixed-interface normal modes (default 30)")
    parser.add_argument("--element", choices=("tet4", "tet10"), default=None,
                        help="quadratic tets (mid-edge nodes added, ≈ 6× the DOF) — the default, as in the "
                             "gearbox (linear tets lock in the 50 mm walls: ≈ 2× too stiff in frequency) — "
                             "or linear tets (fast; first use of tet10 on the coarse mesh ≈ 30–40 s, on the "
                             "full mesh: reduction ≈ 0.5–1.5 min with the 'fast' extra (PARDISO), ≈ 2–3 min "
                             "with SciPy alone, then cached; the full-FE comparison adds one shift-invert eigsh with the same "
                             "factorisation, ≈ 0.5 min, also cached)")
    parser.add_argument("--n-freq", type=int, default=10, help="frequencies to compare (default 10)")
    parser.add_argument("--seat-sets", default=None,
                        help="comma-separated seat node-set names of a user FILE (default: the four seed seats)")
    parser.add_argument("--base-set", default="base", help="base node-set name (default: base)")
    parser.add_argument("--length-unit-m", type=float, default=1.0, help="mesh-file length unit [m] (mm: 0.001)")
    parser.add_argument("--no-cache", action="store_true", help="recompute (and rewrite) the cached reduction")
    parser.add_argument("--vtu", default=None, metavar="FILE", help="write the first modes to a .vtu (ParaView)")
    parser.add_argument("--png", default=None, metavar="FILE", help="write a PNG of the first 6 modes")
    add_cache_dir_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


#: plausible size of a gearbox housing: largest extent of the mesh [m]; outside, the length unit is wrong
HOUSING_SIZE_M = (0.02, 50.0)


def check_mesh_file(path, seats, base: str, unit: float) -> None:
    """Before the reduction: the mesh file is not empty and its size in metres is that of a housing (a file in
    mm read as metres is 1000× too large — the eigen-solver would fail far later with a linear-algebra
    message)."""
    import os

    from gearbox_mbs.errors import ParameterError
    from gearbox_mbs.fem.mesh import load_mesh
    if os.path.isfile(path) and os.path.getsize(path) == 0:
        raise ParameterError("--mesh", str(path), "is an empty file (0 bytes): give a tetrahedral mesh (.msh, .vtu, "
                             ".inp)")
    mesh = load_mesh(path, seats, base, unit)
    extent = float((mesh.points.max(axis=0) - mesh.points.min(axis=0)).max())
    lo, hi = HOUSING_SIZE_M
    if not lo <= extent <= hi:
        guess = 1e-3 * unit if extent > hi else 1e3 * unit
        raise ParameterError("--length-unit-m", unit, f"makes the mesh {path} {extent:.4g} m large; a gearbox "
                             f"housing is {lo:g}–{hi:g} m: is the file in other units? (mm in a file read as m: "
                             f"give --length-unit-m {guess:g})")


def run(args) -> int:
    from gearbox_mbs.cli import emit_json
    from gearbox_mbs.fem.housing import default_element, load_housing, summary
    from gearbox_mbs.fem.mesh import SEAT_NAMES

    from gearbox_mbs.errors import ParameterError
    from gearbox_mbs.fem.housing import LEVELS
    from gearbox_mbs.io import check_output_paths

    n_modes = check_int("--modes", args.modes, 1, 500)
    n_freq = check_int("--n-freq", args.n_freq, 1, 100)
    unit = check_real("--length-unit-m", args.length_unit_m, 0, None, lo_open=True, unit="m")
    seats = tuple(s.strip() for s in args.seat_sets.split(",") if s.strip()) if args.seat_sets else SEAT_NAMES
    if not seats:
        raise ParameterError("--seat-sets", args.seat_sets, "must name at least one node set")
    is_file = args.mesh not in LEVELS
    check_output_paths(inputs=[args.mesh] if is_file else [], **{"--vtu": args.vtu, "--png": args.png})
    if is_file:
        check_mesh_file(args.mesh, seats, args.base_set, unit)
    element = args.element or default_element(args.mesh)        # what the gearbox model uses
    try:
        out = summary(args.mesh, n_modes=n_modes, n_freq=n_freq, seat_names=seats, base_name=args.base_set,
                      length_unit_m=unit, use_cache=not args.no_cache, element=element)
    except Exception as err:      # scipy's eigensolvers: LinAlgError / ValueError about the matrices
        if "positive definite" not in str(err):
            raise
        raise ValueError(f"--mesh {args.mesh}: the housing's FE matrices are not positive definite (the "
                         "eigen-solver failed): check the mesh's length unit (--length-unit-m), degenerate or "
                         "sliver elements and that the base node set holds the housing") from None
    if args.vtu or args.png:
        from gearbox_mbs.fem import vtu
        h = load_housing(args.mesh, n_modes=n_modes, seat_names=seats, base_name=args.base_set,
                         length_unit_m=unit, element=element)
        if args.vtu:
            out["vtu"] = str(vtu.write_modes_vtu(h, args.vtu, n=n_freq))
        if args.png:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from gearbox_mbs.io import save_figure_atomic
            fig = vtu.plot_modes(h, n=6)
            out["png"] = str(save_figure_atomic(fig, args.png, dpi=110))
            plt.close(fig)
    if args.json:
        emit_json(out)
        return 0
    print(f"housing mesh {out['mesh']} ({out['element']}): {out['n_nodes']} nodes, {out['n_tets']} tets, "
          f"{out['mass_kg']:.0f} kg; {out['n_static']} static + {out['n_modes']} fixed-interface modes; "
          f"reduction {out['reduction_s']:.2f} s{' (cached)' if out['cached'] else ''}")
    print(f"{'mode':>4} {'full FE [Hz]':>13} {'reduced [Hz]':>13} {'diff [%]':>9}")
    for k, (a, b) in enumerate(zip(out["f_full_hz"], out["f_reduced_hz"])):
        print(f"{k + 1:>4} {a:13.2f} {b:13.2f} {100 * (b - a) / a:9.3f}")
    for key in ("vtu", "png"):
        if key in out:
            print(f"wrote {out[key]}")
    return 0
