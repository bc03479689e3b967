"""``gearbox-mbs run NAME|SCENARIO.py [--housing rigid|coarse|full] [--housing-element tet10|tet4] [--t-end S]
[--formulation linear|nonlinear] [--level full|coarse|test] [--out FILE.npz] [--force] [--quiet] [--json]``.

NAME is a bundled scenario (:mod:`gearbox_mbs.catalog.scenarios`: ``baseline``, ``tilt_0p03deg``, ...);
SCENARIO.py a script of your own. The script defines ``scenario(level) -> Scenario`` and ``gearbox(level) -> GearTrain`` (or a
module attribute ``GEARBOX``); ``--level`` picks the model size ('full' by default: the seed's shafts of
100/106 elements; 'coarse': 20/21). ``--formulation`` picks the linear (default, fast) or the nonlinear model.

Before it starts, the run's cost is estimated (time steps, memory of the time histories, a lower bound of the
time): above :data:`MAX_STEPS` steps or half the RAM it is refused unless ``--force``. Ctrl-C (or SIGTERM)
during the time integration stops it and writes what was computed, with status 'interrupted' (exit 130).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys

from gearbox_mbs.catalog import load_scenario, scenario_names


def add_arguments(parser) -> None:
    parser.add_argument("scenario", help=f"a bundled scenario ({', '.join(scenario_names())}) or a scenario "
                                         "script FILE.py defining gearbox(level) and scenario(level)")
    parser.add_argument("--housing", default="rigid", choices=["rigid", "coarse", "full"],
                        help="housing model (default rigid: bearings to ground)")
    add_formulation_argument(parser)
    parser.add_argument("--housing-formulation", default="linear", choices=["linear", "ffrf"],
                        help="flexible housing as a fixed-base linear superelement (default) or an FFRF body")
    parser.add_argument("--housing-element", default=None, choices=["tet10", "tet4"],
                        help="finite element of the flexible housing (default tet10, quadratic: linear tets "
                             "lock in the housing walls, first mode ~2x too high; tet4 only for quick checks)")
    parser.add_argument("--t-end", type=float, default=None, help="simulated time [s] (default: the scenario's)")
    parser.add_argument("--out", default=None, help="results file (.npz); default <scenario name>.npz")
    parser.add_argument("--level", default="full",
                        help="model size passed to the script: full (default; the seed's shafts of 100/106 "
                             "elements) | coarse (20/21 elements) | test (tiny, for tests)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no cost estimate")
    parser.add_argument("--force", action="store_true",
                        help=f"run even when the estimate exceeds {MAX_STEPS:,} time steps or half the RAM")
    add_cache_dir_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def add_formulation_argument(parser) -> None:
    """``--formulation`` of ``run`` / ``study`` / ``sweep``."""
    parser.add_argument("--formulation", default="linear", choices=["linear", "nonlinear"],
                        help="linear (default): linear FE rotors about the nominal spin with the nonlinear sliced "
                             "meshes, condensed — seconds per case; nonlinear: geometrically exact spinning "
                             "beams (≈ 10-20x slower; the two agree to < 1 %% on the seed gearbox, "
                             "validation/linear_formulation.md)")


def add_cache_dir_argument(parser) -> None:
    """``--cache-dir`` of the commands that reduce a housing (applied by :func:`gearbox_mbs.cli.main`)."""
    parser.add_argument("--cache-dir", default=None, metavar="DIR",
                        help="cache folder for housing reductions and generated meshes (default: "
                             "$GEARBOX_MBS_CACHE_DIR, else the per-user cache folder)")


def housing_element_option(args):
    """``--housing-element`` of ``run`` / ``study`` (None: the level's default); an error with ``--housing rigid``,
    where it would be ignored silently."""
    element = getattr(args, "housing_element", None)
    if args.housing == "rigid" and element is not None:
        raise ValueError(f"--housing-element = {element!r} is invalid with --housing rigid (no housing "
                         "finite elements): leave it out, or choose --housing coarse|full")
    return element


#: refused without --force: more time steps than this [-] (≈ 100 s simulated at a 250 Hz mesh frequency and
#: 40 steps per mesh period) ...
MAX_STEPS = 1_000_000
#: ... or more memory than this share of the machine's RAM for the stored time histories [-]
MAX_MEMORY_SHARE = 0.5
#: a run expected to take longer than this gets a one-line estimate first [s]
NOTICE_S = 60.0
#: the fastest time per step seen on an idle machine at the test level [ms] (linear, nonlinear): the
#: estimate is a lower bound (larger models and a loaded machine take longer)
MS_PER_STEP_FLOOR = {"linear": 1.0, "nonlinear": 3.0}


def _call(mod, name: str, level: str):
    from gearbox_mbs.catalog import call_script
    obj = getattr(mod, name, None)
    if obj is None:
        obj = getattr(mod, name.upper(), None)
    where = getattr(mod, "__file__", "the scenario script")
    if obj is None:
        raise ValueError(f"{where}: the scenario script defines neither {name}(level) nor {name.upper()}")
    return call_script(mod, obj, level) if callable(obj) else obj


def _check_returned(mod, sc, gb) -> None:
    from gearbox_mbs.inputs.train import GearTrain
    from gearbox_mbs.inputs.scenario import Scenario
    where = getattr(mod, "__file__", "the scenario script")
    for name, obj, cls in (("scenario", sc, Scenario), ("gearbox", gb, GearTrain)):
        if not isinstance(obj, cls):
            raise ValueError(f"{where}: {name}(level) returned a {type(obj).__name__}, not a {cls.__name__}")


def scenario_objects(scenario: str, level: str):
    """(Scenario, GearTrain) of a bundled scenario name or a script file at model size ``level``: a bundled
    script's level checked as ``--level``, a script's failure one line with its file:line, the returned types
    checked."""
    from gearbox_mbs.catalog import is_path
    if not is_path(scenario):      # the bundled scripts' model sizes (a script of one's own may have others)
        from gearbox_mbs.errors import check_choice
        check_choice("--level", level, ("test", "coarse", "full"))
    mod = load_scenario(scenario)
    sc = _call(mod, "scenario", level)
    gb = _call(mod, "gearbox", level)
    _check_returned(mod, sc, gb)
    return sc, gb


def _total_memory() -> float | None:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):   # not POSIX
        return None


def estimate(sim) -> dict:
    """Cost of ``sim.run()`` from its built model, before it starts: ``steps`` [-], ``dt`` [s], ``memory_bytes``
    (the stored time histories and the channels made from them) [B], ``seconds_min`` [s] (a lower bound:
    :data:`MS_PER_STEP_FLOOR` per step) and ``t_end`` [s]."""
    model = sim.model or sim.build()
    solver = sim.solver
    fm = float(model.mesh_frequency)
    dt = solver.dt if solver.dt is not None else (1.0 / (fm * solver.steps_per_mesh) if fm > 0 else 1e-4)
    steps = int(round(sim.scenario.t_end / dt))
    if sim.formulation == "linear":
        stored = (1 + model.n_solved) * (3 if model.housing_sensors else 2)
    else:
        nodes = len(model.gear_half_nodes) + 1 + len(model.load_nodes)
        stored = 16 * nodes + 4 * len(model.bearing_objects)
    gb = sim.gearbox
    channels = 20 * len(gb.meshes) + 6 * len(gb.bearings) + 2 * len(gb.shafts)
    return dict(t_end=sim.scenario.t_end, steps=steps, dt=dt, memory_bytes=8.0 * steps * 2 * (stored + channels),
                seconds_min=steps * MS_PER_STEP_FLOOR[sim.formulation] * 1e-3)


def _duration(s: float) -> str:
    return f"{s:.0f} s" if s < 120 else f"{s / 60:.0f} min" if s < 7200 else f"{s / 3600:.1f} h"


def check_cost(est: dict, force: bool, quiet: bool) -> None:
    """Refuse a run above :data:`MAX_STEPS` or :data:`MAX_MEMORY_SHARE` of the RAM unless ``force``; a
    one-line estimate on stderr for a long run (unless ``quiet``)."""
    from gearbox_mbs.errors import ParameterError
    ram = _total_memory()
    mem_gb = est["memory_bytes"] / 1e9
    text = (f"{est['steps']:,} steps of {est['dt']:.3g} s, ≈ {mem_gb:.2g} GB of time histories, at least "
            f"{_duration(est['seconds_min'])}")
    too_big = est["steps"] > MAX_STEPS or (ram is not None and est["memory_bytes"] > MAX_MEMORY_SHARE * ram)
    if too_big and not force:
        limit = f"{MAX_STEPS:,} steps" + (f" and {MAX_MEMORY_SHARE * ram / 1e9:.2g} GB (half the RAM)" if ram else "")
        raise ParameterError("--t-end", est["t_end"], f"is too long: {text}; the limit is {limit}: "
                             "shorten --t-end, or add --force to run it anyway")
    if not quiet and (too_big or est["seconds_min"] > NOTICE_S):
        sys.stderr.write(f"gearbox-mbs run: this run takes {text}\n")


class UserInterrupt(Exception):
    """Raised by the first Ctrl-C (SIGINT) or SIGTERM during a run: an ``Exception`` (not a
    ``KeyboardInterrupt``), so that the time integration stops like a failed step and keeps its data."""


@contextlib.contextmanager
def keep_data_on_interrupt():
    """Within the block the first SIGINT/SIGTERM raises :class:`UserInterrupt` (a second one stops at once);
    yields a dict whose ``signal`` is then the signal's name."""
    state = {"signal": None}
    old = {}

    def handler(signum, frame):
        state["signal"] = signal.Signals(signum).name
        for sig, h in old.items():           # a second Ctrl-C: the usual KeyboardInterrupt
            signal.signal(sig, signal.default_int_handler if sig == signal.SIGINT else h)
        raise UserInterrupt(f"stopped by the user ({state['signal']})")

    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, handler)
    except ValueError:      # not the main thread: no handler, the usual behaviour
        old.clear()
    try:
        yield state
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def run(args) -> int:
    from gearbox_mbs.catalog import is_path
    from gearbox_mbs.cli import emit_json
    from gearbox_mbs.errors import check_real
    from gearbox_mbs.io import check_output_paths
    from gearbox_mbs.simulation import Simulation

    if args.t_end is not None:
        check_real("--t-end", args.t_end, 0.0, 1e4, lo_open=True, unit="s")
    element = housing_element_option(args)
    sc, gb = scenario_objects(args.scenario, args.level)
    out = args.out or f"{sc.name}.npz"
    inputs = [args.scenario] if is_path(args.scenario) else []
    check_output_paths(inputs=inputs, npz=("--out",), **{"--out": out})   # before the run, not after it
    sim = Simulation(gb, sc, housing=args.housing, quiet=args.quiet or args.json, t_end=args.t_end,
                     housing_formulation=args.housing_formulation,
                     housing_element=element, formulation=args.formulation)
    sim.build()
    check_cost(estimate(sim), args.force, args.quiet)
    with keep_data_on_interrupt() as stop:
        try:
            res = sim.run()
        except UserInterrupt:    # outside the time integration (nothing computed yet, or while collecting)
            raise KeyboardInterrupt from None
    t_reached = float(res.time[-1]) if len(res.time) else 0.0
    if stop["signal"] and (res.status != "ok" or t_reached < sim.scenario.t_end - 1e-9):
        res.status = res.metadata["status"] = "interrupted"
        res.metadata["message"] = (f"interrupted by the user ({stop['signal']}) at t = {t_reached:.4g} s of "
                                   f"{sim.scenario.t_end:.4g} s")
    path = res.save(out)
    mf = {k.split(".", 1)[1]: res.mean(k) for k in res.channels if k.startswith("mesh_force.")}
    summary = dict(status=res.status, out=path, scenario=sc.name, housing=args.housing,
                   formulation=res.metadata.get("formulation"), level=args.level,
                   housing_element=res.metadata.get("housing_element"),
                   t_end=t_reached, steps=res.stats.get("steps"),
                   wall_s=res.stats.get("wall_s"), ms_per_step=res.stats.get("ms_per_step"),
                   newton_iterations=res.stats.get("newton_iterations"), message=res.metadata.get("message", ""),
                   mesh_frequency_hz=res.metadata.get("mesh_frequency_hz"), mean_mesh_force=mf)
    if args.json:
        emit_json(summary)
    else:
        forces = ", ".join(f"{k} {v / 1e3:.1f} kN" for k, v in mf.items())
        line = (f"{res.status}: {summary['steps']} steps to t = {summary['t_end']:.4g} s in {summary['wall_s']:.1f} s "
                f"({summary['ms_per_step']:.2f} ms/step); mean mesh force {forces}; wrote {path}")
        if res.status != "ok":
            line += f" — {summary['message']}"
        print(line)
    return 0 if res.status == "ok" else 130 if res.status == "interrupted" else 1
