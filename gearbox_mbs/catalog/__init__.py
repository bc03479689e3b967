"""Built-in data shipped with the package: parameter sets, scenario scripts, the coarse housing mesh.

- :mod:`gearbox_mbs.catalog.gearboxes` — cited parameter sets (seed 000 pair, seed 001 power split, seed 002/003
  gearbox, seed 004 star train, the ROSS reference rotor);
- :mod:`gearbox_mbs.catalog.scenarios` — scenario scripts, each with ``gearbox(level)`` and ``scenario(level)``;
  ``gearbox-mbs run NAME`` runs one by name (:func:`scenario_names`), ``gearbox-mbs run FILE.py`` a script of
  your own written the same way;
- ``sweeps/`` — sweep definitions (``.toml``) built from bundled scenarios only: ``gearbox-mbs sweep NAME``
  (:func:`sweep_names`, :func:`sweep_path`);
- ``meshes/`` — the committed coarse housing mesh and its registry (sha256, unit, counts).

>>> from gearbox_mbs.catalog.scenarios import baseline      # doctest: +SKIP
>>> load_scenario("baseline") is baseline                   # doctest: +SKIP
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from gearbox_mbs.errors import ParameterError, ScriptError

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
SWEEP_DIR = Path(__file__).resolve().parent / "sweeps"


def scenario_names() -> list[str]:
    """Names of the bundled scenario scripts (``baseline``, ``tilt_0p03deg``, ...), sorted."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.py") if not p.stem.startswith("_"))


def sweep_names() -> list[str]:
    """Names of the bundled sweeps (``tilt_sweep``, ``tolerance_mc``, ...), sorted."""
    return sorted(p.stem for p in SWEEP_DIR.glob("*.toml"))


def sweep_path(name: str) -> Path:
    """The file of the bundled sweep ``name``; unknown name → ParameterError listing them."""
    if name not in sweep_names():
        raise ParameterError("sweep", name, f"must be a bundled sweep ({', '.join(sweep_names())}) or a sweep file "
                             "(.toml, or .py defining SWEEP)")
    return SWEEP_DIR / f"{name}.toml"


def is_path(text) -> bool:
    """True when ``text`` names a file (ends in ``.py`` or holds a folder separator), not a bundled name."""
    s = str(text)
    return s.endswith(".py") or "/" in s or "\\" in s


def load_scenario(name_or_path) -> ModuleType:
    """A bundled scenario by name (``"baseline"``) or a scenario script file (``"my_case.py"``) as a module.

    Unknown name → :class:`~gearbox_mbs.errors.ParameterError` listing the bundled names; missing file →
    :class:`FileNotFoundError`; a file that is not a ``.py`` script (e.g. a sweep's ``.toml``) →
    ParameterError; a script that fails to import → :class:`~gearbox_mbs.errors.ScriptError` (``file:line``).
    """
    text = str(name_or_path)
    suffix = Path(text).suffix.lower()
    if suffix == ".toml":
        raise ParameterError("scenario", text, "is a sweep definition (.toml), not a scenario script: run it with "
                             f"`gearbox-mbs sweep {text}`")
    if not is_path(text):
        names = scenario_names()
        if text not in names:
            raise ParameterError("scenario", text, f"must be a bundled scenario ({', '.join(names)}) or a "
                                 "scenario script FILE.py")
        return importlib.import_module(f"{__name__}.scenarios.{text}")
    if suffix != ".py":
        raise ParameterError("scenario", text, "must be a scenario script ending in .py (or a bundled name: "
                             f"{', '.join(scenario_names())})")
    path = Path(text)
    if not path.is_file() and path.name[:-3] in scenario_names() and len(path.parts) == 1:
        raise FileNotFoundError(2, f"No such scenario file (the bundled scenario is run by its name: "
                                   f"`gearbox-mbs run {path.name[:-3]}`)", text)
    return load_script(text)


def load_script(path) -> ModuleType:
    """Import a script file (a scenario of your own) as a module; missing file → FileNotFoundError."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "No such scenario/script file", str(path))
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:10]
    return import_file_module(path, f"_gearbox_script_{path.stem}_{digest}")


def import_file_module(path, name: str) -> ModuleType:
    """Import the Python file ``path`` as module ``name`` once (kept in ``sys.modules``, so workers and repeated
    calls reuse it; removed again when the file fails to execute).

    A syntax error, a failed import or any exception while the file runs raises
    :class:`~gearbox_mbs.errors.ScriptError` (one line: ``file:line: …``; the original as its cause).
    """
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    try:
        spec.loader.exec_module(mod)
    except (Exception, SystemExit) as err:
        del sys.modules[name]
        raise ScriptError(path, err, "loading the script") from err
    except BaseException:
        del sys.modules[name]
        raise
    return mod


def call_script(mod: ModuleType, fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` of a script module ``mod``; an exception raised by the script's own code becomes
    a :class:`~gearbox_mbs.errors.ScriptError` naming its ``file:line``. A
    :class:`~gearbox_mbs.errors.ParameterError` (a value the script passed to us) and the ValueErrors of a
    bundled script (one-line messages of ours) pass unchanged."""
    try:
        return fn(*args, **kwargs)
    except ParameterError:
        raise
    except Exception as err:
        path = getattr(mod, "__file__", None)
        bundled = mod.__name__.startswith(__name__ + ".")
        if path is None or (bundled and isinstance(err, ValueError)):
            raise
        raise ScriptError(path, err, f"{getattr(fn, '__name__', 'calling')}()") from err
