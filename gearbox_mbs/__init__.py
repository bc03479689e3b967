"""gearbox_mbs — dynamics of herringbone (double-helical) gear transmissions.

SI units throughout (m, kg, s, N, rad); non-SI values only at the edges, with the unit in the name
(``speed_rpm``, ``tilt_deg``). Exudyn is imported only inside :mod:`gearbox_mbs.mbs` (and the
Craig–Bampton call in :mod:`gearbox_mbs.fem`), and only when a model is built. Caches live in the per-user
folder of :mod:`gearbox_mbs.cache`. The parts and what may import what: ``docs/architecture.md``.

The public API, importable from here::

    from gearbox_mbs import Simulation, Scenario, SolverSettings, Results, GearTrain

Importing the package loads none of the heavy modules; each name below is imported on first use.
"""

from importlib import import_module

from gearbox_mbs import cache as _cache

_cache.configure_numba()   # before any kernel module imports numba: its disk cache goes to our cache folder

__version__ = "0.1.0"

#: public name → module that defines it
_PUBLIC = {
    "Simulation": "gearbox_mbs.simulation",
    "OutputSettings": "gearbox_mbs.simulation",
    "Scenario": "gearbox_mbs.inputs.scenario",
    "SolverSettings": "gearbox_mbs.inputs.solver",
    "Material": "gearbox_mbs.inputs.material",
    "HelicalGear": "gearbox_mbs.inputs.gears",
    "HerringboneGear": "gearbox_mbs.inputs.gears",
    "GearPair": "gearbox_mbs.inputs.gears",
    "GearTrain": "gearbox_mbs.inputs.train",
    "Shaft": "gearbox_mbs.inputs.train",
    "ShaftSegment": "gearbox_mbs.inputs.train",
    "GearOnShaft": "gearbox_mbs.inputs.train",
    "Bearing": "gearbox_mbs.inputs.train",
    "Mesh": "gearbox_mbs.inputs.train",
    "HalfDeviation": "gearbox_mbs.geometry.deviations",
    "Results": "gearbox_mbs.post.results",
    "ParameterError": "gearbox_mbs.errors",
    "load_scenario": "gearbox_mbs.catalog",
    "scenario_names": "gearbox_mbs.catalog",
}

__all__ = sorted(_PUBLIC) + ["__version__"]


def __getattr__(name):
    if name in _PUBLIC:
        value = getattr(import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'gearbox_mbs' has no attribute {name!r}")


def __dir__():
    return __all__
