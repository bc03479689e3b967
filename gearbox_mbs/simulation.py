"""``Simulation(gearbox, scenario, housing=..., solver=..., output=...).run() → Results``.

The one entry point the CLI, studies and sweeps call. Exudyn is imported lazily (inside
:mod:`gearbox_mbs.mbs`), so importing this module is cheap.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real, ParameterError
from gearbox_mbs.fem.housing import default_element, ELEMENTS, load_housing
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.inputs.train import GearTrain
from gearbox_mbs.post.results import Results

HOUSINGS = ("rigid", "coarse", "full")
#: 'linear': linear FE rotors about the nominal spin + nonlinear sliced meshes (one sparse superelement);
#: 'nonlinear': geometrically exact spinning beams on Euler-parameter nodes
FORMULATIONS = ("linear", "nonlinear")


@dataclass(frozen=True)
class OutputSettings:
    """What to keep.

    Parameters
    ----------
    decimate : keep every n-th time step [-]
    """

    decimate: int = 1

    def __post_init__(self):
        check_int("decimate", self.decimate, 1, 10**6)


def _jsonable(obj):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        d = {"type": type(obj).__name__}
        for f in dataclasses.fields(obj):
            if f.name.startswith("_"):
                continue
            d[f.name] = _jsonable(getattr(obj, f.name))
        return d
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (np.generic,)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return repr(obj)


def resolve_housing_element(housing, element):
    """The finite element ('tet4' | 'tet10') of ``housing`` ('rigid' | a mesh level | a reduced housing), or
    None for the rigid housing; ``element`` None = the level's default
    (:func:`gearbox_mbs.fem.housing.default_element`) or the reduced housing's own element."""

    if element is not None:
        check_choice("housing_element", element, ELEMENTS)
    if housing is None or (isinstance(housing, str) and housing == "rigid"):
        return None
    if isinstance(housing, str):
        return element or default_element(housing)
    own = (getattr(housing, "settings", None) or {}).get("element")
    if element is not None and own is not None and element != own:
        raise ParameterError("housing_element", element, f"must be {own!r} (the element of the given reduced "
                                                          "housing) or None")
    return own or element


class Simulation:
    """One run of the Exudyn gearbox model.

    Parameters
    ----------
    gearbox : :class:`~gearbox_mbs.inputs.train.GearTrain`
    scenario : :class:`~gearbox_mbs.inputs.scenario.Scenario`
    housing : 'rigid' (bearings to ground), 'coarse' / 'full' (the reduced flexible housing of that mesh
        level, :func:`gearbox_mbs.fem.housing.load_housing`), or a reduced housing object
    solver : :class:`~gearbox_mbs.inputs.solver.SolverSettings` (default: the scenario's)
    output : :class:`OutputSettings`
    quiet : no progress bar
    t_end : override of the scenario's simulated time [s]
    housing_formulation : 'linear' (default) or 'ffrf' — see :func:`gearbox_mbs.mbs.housing.add_housing`
    housing_element : 'tet10' | 'tet4' | None — finite element of a housing given as a mesh level; None = the
        level's prediction default (:data:`gearbox_mbs.fem.housing.DEFAULT_GEARBOX_ELEMENT`: 'tet10', since
        linear tets lock in the housing walls and give a first mode ≈ 2× too high, validation/housing.md).
        'tet4' is the fast choice for tests that only check plumbing. For a reduced housing object the
        element is the object's (a different explicit value raises ValueError). Recorded in the results
        metadata (``housing_element``, with ``housing_f1_hz``, the reduced housing's first frequency).
    formulation : 'linear' (default: linear FE rotors about the nominal spin with the same nonlinear mesh
        laws, condensed into one sparse superelement, :mod:`gearbox_mbs.mbs.linear_model`) or 'nonlinear'
        (geometrically exact spinning beams, :mod:`gearbox_mbs.mbs.builder`; their material damping β K applied by
        :class:`gearbox_mbs.mbs.shaft.ShaftDamping`, as Exudyn 1.13.6's beam ignores the section damping
        matrix); recorded in the metadata
    """

    def __init__(self, gearbox: GearTrain, scenario: Scenario, housing="rigid", solver: SolverSettings | None = None,
                 output: OutputSettings | None = None, quiet: bool = False, t_end: float | None = None,
                 housing_formulation: str = "linear", housing_element: str | None = None,
                 formulation: str = "linear"):
        if not isinstance(gearbox, GearTrain):
            raise ParameterError("gearbox", type(gearbox).__name__, "must be a GearTrain")
        if not isinstance(scenario, Scenario):
            raise ParameterError("scenario", type(scenario).__name__, "must be a Scenario")
        if isinstance(housing, str) and housing not in HOUSINGS:
            raise ParameterError("housing", housing, f"must be one of {list(HOUSINGS)} or a reduced housing")
        if not (housing is None or isinstance(housing, str) or hasattr(housing, "stiffness_reduced")):
            raise ParameterError("housing", type(housing).__name__, f"must be one of {list(HOUSINGS)} or a reduced "
                                 "housing (gearbox_mbs.fem.housing.load_housing)")
        if output is not None and not isinstance(output, OutputSettings):
            raise ParameterError("output", type(output).__name__, "must be an OutputSettings or None")
        quiet = check_bool("quiet", quiet)
        if t_end is not None:
            t_end = check_real("t_end", t_end, 0.0, 1e4, lo_open=True, unit="s")
            ss = scenario.steady_start
            scenario = scenario.with_(t_end=t_end, steady_start=ss if ss is not None and ss < t_end else None)
        self.gearbox = gearbox
        self.scenario = scenario
        self.housing = housing
        self.housing_formulation = check_choice("housing_formulation", housing_formulation, ("linear", "ffrf"))
        self.formulation = check_choice("formulation", formulation, FORMULATIONS)
        if self.formulation == "linear" and self.housing_formulation != "linear":
            raise ParameterError("housing_formulation", housing_formulation,
                                 "must be 'linear' with formulation='linear' (the housing enters the linear model "
                                 "as its constant Craig–Bampton matrices); 'ffrf' needs formulation='nonlinear'")
        self.housing_element = resolve_housing_element(housing, housing_element)
        self.solver = solver or scenario.solver
        if not isinstance(self.solver, SolverSettings):
            raise ParameterError("solver", type(self.solver).__name__, "must be a SolverSettings")
        self.output = output or OutputSettings()
        self.quiet = quiet
        self.model = None

    def _housing_object(self):
        if self.housing is None or (isinstance(self.housing, str) and self.housing == "rigid"):
            return None
        if isinstance(self.housing, str):

            return load_housing(self.housing, element=self.housing_element)
        return self.housing

    def build(self):
        """Build (and keep) the Exudyn model without running it."""
        t0 = time.perf_counter()
        if self.formulation == "linear":
            from gearbox_mbs.mbs.housing import sensor_node
            from gearbox_mbs.mbs.linear_model import assemble_linear_model

            self.model = assemble_linear_model(self.gearbox, self.scenario, housing=self._housing_object(),
                                               compiled=self.solver.compiled)
            if self.model.housing is not None:
                for b in self.gearbox.bearings:     # one sensor per seat, as the nonlinear model
                    if b.seat not in self.model.housing_sensors:
                        self.model.housing_sensors[b.seat] = sensor_node(self.model.housing, b.seat)
            self.build_s = time.perf_counter() - t0
            return self.model
        from gearbox_mbs.mbs.builder import build_model

        self.model = build_model(self.gearbox, self.scenario, housing=self._housing_object(),
                                 compiled=self.solver.compiled, housing_formulation=self.housing_formulation,
                                 rotation_nodes=self.solver.rotation_nodes)
        hs = self.model.housing
        if hs is not None:
            for b in self.gearbox.bearings:     # one sensor per seat (several bearings may share a seat)
                if b.seat in hs.seat_markers and b.seat not in hs.sensors:
                    hs.add_acceleration_sensor(b.seat, b.seat)
        self.build_s = time.perf_counter() - t0
        return self.model

    def run(self) -> Results:
        """Integrate and return :class:`~gearbox_mbs.post.results.Results` (status 'failed' keeps partial data)."""
        model = self.model or self.build()
        if self.formulation == "linear":
            from gearbox_mbs.mbs.linear_model import integrate_linear, linear_channels

            raw = integrate_linear(model, self.solver, self.scenario.t_end, quiet=self.quiet)
            ch = linear_channels(model, raw)
            housing_f1 = float(model.housing.f_reduced_hz[0]) if model.housing is not None else None
        else:
            from gearbox_mbs.mbs.postprocess import channels
            from gearbox_mbs.mbs.solve import integrate

            raw = integrate(model, self.solver, self.scenario.t_end, quiet=self.quiet)
            ch = channels(model, raw)
            housing_f1 = float(model.housing.housing.f_reduced_hz[0]) if model.housing is not None else None
        n_nodes = model.info.get("n_nodes")
        drive = dict(k_p=model.info.get("drive_kp"), k_d=model.info.get("drive_kd"))
        t = raw["time"]
        d = self.output.decimate
        if d > 1:
            t = t[::d]
            ch = {k: v[::d] for k, v in ch.items()}
        from gearbox_mbs.mbs import exudyn_version

        meta = dict(
            gearbox=_jsonable(self.gearbox), scenario=self.scenario.describe(), solver=_jsonable(self.solver),
            housing=self.housing if isinstance(self.housing, str) else type(self.housing).__name__,
            formulation=self.formulation,
            housing_formulation=self.housing_formulation, housing_element=self.housing_element,
            housing_f1_hz=housing_f1,
            versions=dict(exudyn=exudyn_version(), numpy=np.__version__,
                          python=platform.python_version()),
            seed=self.scenario.seed, message=raw["message"], t_reached=raw["t_reached"],
            steady_start=self.scenario.steady_window_start, mesh_frequency_hz=model.mesh_frequency,
            shaft_speed_ratios=model.ratios, nodes_per_shaft=n_nodes, drive=drive,
            status=raw["status"],
        )
        stats = dict(raw["stats"])
        stats["build_s"] = getattr(self, "build_s", 0.0)
        return Results(time=t, channels=ch, metadata=meta, status=raw["status"], stats=stats)
