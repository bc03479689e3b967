"""The per-user cache folder: housing reductions, generated meshes, compiled numba kernels.

Where: ``$GEARBOX_MBS_CACHE_DIR`` when set, else the platform's user cache folder (platformdirs:
``~/.cache/gearbox_mbs`` on Linux, ``~/Library/Caches/gearbox_mbs`` on macOS,
``%LOCALAPPDATA%\\gearbox_mbs\\Cache`` on Windows) — never the source tree or site-packages. The commands
that reduce a housing take ``--cache-dir DIR`` (:func:`set_root`: for the process and the workers it starts).

Sub-folders: ``housing/`` (Craig–Bampton reductions and full-FE frequencies), ``meshes/`` (generated
meshes), ``numba/`` (compiled kernels). Entries are named by a hash of what they are computed from (mesh
bytes + settings) and checked when read (:func:`load_verified`): a truncated or stale entry is rebuilt with
a one-line notice on stderr. Deleting the folder is always safe.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from gearbox_mbs.errors import ParameterError

#: environment variable naming the cache folder (read at every call: set it any time before the work)
ENV_VAR = "GEARBOX_MBS_CACHE_DIR"


class _UserCache:
    """Default of every ``cache_dir`` argument: the per-user cache folder, looked up at call time."""

    def __repr__(self) -> str:
        return "USER_CACHE"


USER_CACHE = _UserCache()


def root() -> Path:
    """The cache folder: ``$GEARBOX_MBS_CACHE_DIR`` or the platform's per-user cache folder."""
    env = os.environ.get(ENV_VAR, "").strip()
    if env:
        return Path(env).expanduser().absolute()
    import platformdirs
    return Path(platformdirs.user_cache_dir("gearbox_mbs", appauthor=False))


def folder(cache_dir, kind: str) -> Path | None:
    """The folder of one kind of entry (``"housing"``, ``"meshes"``, ``"numba"``).

    ``cache_dir`` :data:`USER_CACHE` → ``root()/kind``; ``None`` → ``None`` (no cache); a path → that folder.
    """
    if cache_dir is None:
        return None
    return root() / kind if cache_dir is USER_CACHE else Path(cache_dir)


def set_root(path) -> Path:
    """Use ``path`` as the cache folder of this process and the processes it starts (``--cache-dir``)."""
    p = Path(path).expanduser().absolute()
    if p.exists() and not p.is_dir():
        raise ParameterError("--cache-dir", str(path), "is a file: give a folder")
    os.environ[ENV_VAR] = str(p)
    if _numba_dir_is_ours():
        os.environ["NUMBA_CACHE_DIR"] = str(p / "numba")
    return p


_NUMBA_SET_HERE = False


def _numba_dir_is_ours() -> bool:
    return _NUMBA_SET_HERE and "numba" not in sys.modules


def configure_numba() -> None:
    """Point numba's on-disk kernel cache (``cache=True``) to ``root()/numba`` unless ``NUMBA_CACHE_DIR`` is
    set: numba otherwise writes next to the installed sources, which may be read-only. Call before numba
    is imported (the package ``__init__`` does)."""
    global _NUMBA_SET_HERE
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = str(root() / "numba")
        _NUMBA_SET_HERE = True


def load_verified(path, load, check=None):
    """Read a cache entry: ``load(path)``, accepted when ``check(entry)`` is true (or ``check`` is None).

    Returns the entry, or ``None`` when the file is unreadable (truncated, corrupt, another format version)
    or fails the check — after a one-line notice on stderr; the caller then rebuilds and overwrites it.
    """
    try:
        entry = load(path)
        if check is None or check(entry):
            return entry
        why = "does not match its key"
    except Exception as err:   # whatever a damaged file raises (zipfile, numpy, json, KeyError, ...)
        why = f"unreadable: {type(err).__name__}"
    sys.stderr.write(f"gearbox_mbs: cache entry {path} {why}; rebuilding it\n")
    return None
