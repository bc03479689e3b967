"""``gearbox-mbs study [--level full|coarse|test] [--formulation linear|nonlinear] [--housing rigid|coarse|full] [--housing-element tet10|tet4]
[--cases NAME,...] [--t-end S] [--out DIR] [--workers N] [--quiet] [--json]``: the seed 002/003 error-scenario
study (:mod:`gearbox_mbs.workflows.study`).

Runs the cases (default: all seven — perfect, tilt, eccentricity, crowning_tilt, crowning_eccentricity,
field_226hz, field_177hz; add ``tilt_sweep`` for the tilt sweep), skips cases whose results file in DIR already
holds a finished run, and writes DIR/study_table.csv/.md, DIR/study_metrics.csv and DIR/study_*.png.
"""

from __future__ import annotations

from pathlib import Path

from gearbox_mbs.cli.run import add_cache_dir_argument, add_formulation_argument

#: library field → the option it comes from (errors name the option the user typed)
_OPTIONS = {"cases": "--cases", "level": "--level", "housing": "--housing", "housing_element": "--housing-element",
            "t_end": "--t-end", "housing_damping_ratio": "--housing-damping"}


def add_arguments(parser) -> None:
    parser.add_argument("--level", default="full", choices=["test", "coarse", "full"],
                        help="model size of the scenario scripts (default full: the seed's 100/106 shaft "
                             "elements, 20 slices per half, 0.2 s load ramp and 1.5 s; coarse: 20/21 elements; "
                             "test: 8/8 elements, 6 slices, 0.42 s)")
    add_formulation_argument(parser)
    parser.add_argument("--housing", default="coarse", choices=["rigid", "coarse", "full"],
                        help="housing model (default coarse: the committed coarse mesh; rigid gives no "
                             "housing accelerations)")
    parser.add_argument("--housing-element", default=None, choices=["tet10", "tet4"],
                        help="finite element of the flexible housing (default tet10, quadratic; tet4 locks in "
                             "the housing walls: first mode ~2x too high, only for quick checks)")
    parser.add_argument("--housing-damping", type=float, default=None, metavar="ZETA",
                        help="modal damping ratio of every housing mode [-] (default 0.02; 1 %% = 0.01)")
    parser.add_argument("--gear-attachment", default="face_hub", choices=["node", "face", "face_hub"],
                        help="how the gear halves grip their shafts: face_hub (default, as the seed's model: "
                             "RBE2-like over the face width, the gear bodies joining the halves), face, or node "
                             "(one shaft node per half)")
    parser.add_argument("--cases", default="all",
                        help="comma-separated case names, 'all' (default) and/or 'tilt_sweep'")
    parser.add_argument("--t-end", type=float, default=None,
                        help="simulated time [s] (default: 1.5 s; 0.42 s at level test)")
    parser.add_argument("--out", default="out/study", help="output folder (default out/study)")
    parser.add_argument("--workers", type=int, default=2,
                        help="parallel cases (default 2; >1 uses the sweep engine's local process pool)")
    parser.add_argument("--no-figures", action="store_true", help="tables only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_cache_dir_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    from gearbox_mbs.cli import emit_json
    from gearbox_mbs.cli.run import housing_element_option
    from gearbox_mbs.errors import ParameterError, check_int
    from gearbox_mbs.workflows.study import StudySettings, expand_cases, run_study

    element = housing_element_option(args)
    # the options by their option names before any case runs (run_study and StudySettings check the same
    # values again under their field names: out_dir, workers, cases)
    check_int("--workers", args.workers, 1, 64)
    _check_out_folder(args.out)
    try:
        expand_cases(args.cases)
        settings = StudySettings(level=args.level, housing=args.housing, t_end=args.t_end,
                                 housing_element=element, formulation=args.formulation,
                                 gear_attachment=args.gear_attachment,
                                 **({} if args.housing_damping is None else
                                    {"housing_damping_ratio": args.housing_damping}))
    except ParameterError as err:
        option = _OPTIONS.get(err.field)
        if option is None:
            raise
        raise ParameterError(option, err.value, err.valid) from None
    try:
        rep = run_study(args.cases, settings, args.out, workers=args.workers, quiet=args.quiet or args.json,
                        figures=not args.no_figures)
    except ParameterError as err:
        if err.field != "out_dir":
            raise
        raise ParameterError("--out", err.value, err.valid) from None
    ok = all(c["status"] == "ok" for c in rep.cases.values())
    if args.json:
        emit_json(rep.to_dict())
    else:
        for name, c in rep.cases.items():
            state = "skipped (done)" if c["skipped"] else f"{c['status']} in {c['wall_s']:.0f} s"
            print(f"  {name:24s} {state}" + (f" — {c.get('message')}" if c["status"] != "ok" else ""))
        print(f"study: {len(rep.cases)} cases, wrote {rep.table_md} and {rep.table_csv}"
              + (f", {len(rep.figures)} figures" if rep.figures else "") + f" ({rep.wall_s:.0f} s)")
    return 0 if ok else 1


def _check_out_folder(out) -> None:
    """``--out`` must be a folder or a path where one can be made: not a file, not below a file."""
    from gearbox_mbs.errors import ParameterError
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise ParameterError("--out", str(out), "is a file: give a folder (the study writes one results file "
                             "per case and its tables into it)")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError("--out", str(out), f"lies below the file {str(parent)!r}: give a folder")
            break
