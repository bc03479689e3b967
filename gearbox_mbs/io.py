"""Atomic file output (temp file + rename) for results, tables and JSON; no pickles anywhere."""

from __future__ import annotations

import csv
import errno
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from gearbox_mbs.errors import ParameterError


def _atomic(path: str | os.PathLike, write, suffix: str = "") -> Path:
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(21, "Is a directory (give a file name)", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + suffix, dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def save_npz_atomic(path, arrays: dict, metadata: dict | None = None) -> Path:
    """Write ``arrays`` (name → ndarray) and a strict-JSON ``metadata`` string (NaN/inf → null) to ``path``
    atomically."""
    data = {k: np.asarray(v) for k, v in arrays.items()}
    if metadata is not None:
        data["metadata"] = np.array(strict_json_dumps(metadata))
    return _atomic(path, lambda fh: np.savez(fh, **data))


class DamagedFileError(ValueError):
    """A ``.npz`` file that cannot be read: ``str(err)`` names the file and what is wrong with it."""

    def __init__(self, path, reason: str, damaged: bool):
        self.path, self.reason, self.damaged = str(path), reason, damaged
        super().__init__(f"{path} {reason}")


def load_npz(path) -> tuple[dict, dict]:
    """Read a results file → (arrays without ``metadata``, metadata dict).

    Raises FileNotFoundError for a missing file and :class:`DamagedFileError` (a ValueError naming the file)
    for one that is empty, truncated, not an ``.npz`` archive, holds pickled objects or bad metadata; its
    ``damaged`` attribute is True for an empty or truncated archive (what an interrupted copy leaves)."""
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(21, "Is a directory, not an .npz file", str(p))
    size = p.stat().st_size
    if size == 0:
        raise DamagedFileError(p, "is empty (0 bytes): not a readable .npz file", True)
    with open(p, "rb") as fh:
        magic = fh.read(4)
    if magic[:2] != b"PK":
        raise DamagedFileError(p, "is not an .npz file (not a zip archive)", False)
    try:
        with np.load(p, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files if k != "metadata"}
            meta = json.loads(str(f["metadata"])) if "metadata" in f.files else {}
    except json.JSONDecodeError as err:
        raise DamagedFileError(p, f"has unreadable metadata (not JSON: {err})", True) from None
    except ValueError as err:
        if "pickle" not in str(err):
            raise DamagedFileError(p, f"is a damaged .npz file ({err})", True) from None
        raise DamagedFileError(p, "holds pickled (object) arrays, which gearbox_mbs never loads (loading them "
                               "could run code): it was not written by gearbox_mbs", False) from None
    except Exception as err:     # zipfile.BadZipFile, EOFError, zlib.error, OSError of a truncated member, ...
        raise DamagedFileError(p, f"is a damaged (truncated?) .npz archive ({type(err).__name__}: {err})",
                               True) from None
    if not isinstance(meta, dict):
        raise DamagedFileError(p, "has metadata that is not a JSON object", False)
    return arrays, meta


def strict_json_dumps(obj, **kwargs) -> str:
    """``json.dumps`` of ``obj`` as strict JSON: NaN and ±inf become null, numpy values plain numbers."""
    return json.dumps(finite_json(obj), default=_json_default, allow_nan=False, **kwargs)


def save_json_atomic(path, obj) -> Path:
    """Write ``obj`` as indented strict JSON (NaN/inf → null) atomically."""
    text = strict_json_dumps(obj, indent=2).encode()
    return _atomic(path, lambda fh: fh.write(text))


def save_csv_atomic(path, rows: list[dict], fieldnames: list[str] | None = None) -> Path:
    """Write a list of dicts as CSV atomically."""
    fieldnames = fieldnames or (list(rows[0].keys()) if rows else [])

    def write(fh):
        import io as _io
        buf = _io.StringIO()
        w = csv.DictWriter(buf, fieldnames=fieldnames, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
        fh.write(buf.getvalue().encode())
    return _atomic(path, write)


def save_bytes_atomic(path, data: bytes) -> Path:
    """Write raw bytes to ``path`` atomically."""
    return _atomic(path, lambda fh: fh.write(data))


def save_figure_atomic(fig, path, dpi: int = 130) -> Path:
    """Write a matplotlib figure (format from the suffix, default PNG) atomically."""
    import io as _io
    buf = _io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
    return save_bytes_atomic(path, buf.getvalue())


def finite_json(obj):
    """``obj`` with every non-finite float (NaN, ±inf, also numpy's) replaced by ``None`` — strict JSON
    has no NaN; arrays become lists."""
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return finite_json(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def json_default(o):
    """``json.dumps(default=...)`` hook: numpy arrays/scalars and paths."""
    return _json_default(o)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def check_output_paths(inputs=(), npz=(), **paths) -> None:
    """Refuse, before any work, output files that cannot or must not be written: ``option name → path``
    (None: not asked for).

    Refused: a folder, a path below a regular file, a folder that cannot be written (found by creating and
    removing a temporary file in it, or in its nearest existing parent), a path equal to one of ``inputs``
    (input files of the command: writing would replace them), the same path given for two options, and
    — for the options named in ``npz`` — an existing file that is not an ``.npz`` archive (it would be replaced
    by one). Raises the OSError the atomic writers would raise only after the computation, or a
    :class:`~gearbox_mbs.errors.ParameterError`; the CLI turns either into one line and exit 2."""
    seen = {}
    for option, path in paths.items():
        if path is None:
            continue
        p = Path(path)
        if p.is_dir():
            raise IsADirectoryError(21, f"{option} is a folder (give a file name)", str(p))
        for inp in inputs:
            if inp is not None and same_path(p, inp):
                raise ParameterError(option, str(path), f"is the input file {str(inp)!r}: writing would replace "
                                     "it; give another file name")
        key = os.path.realpath(p)
        if key in seen:
            raise ParameterError(option, str(path), f"is also given as {seen[key]}: the second output would "
                                 "replace the first; give two file names")
        seen[key] = option
        if option in npz and p.is_file() and not _is_zip(p):
            raise ParameterError(option, str(path), "exists and is not an .npz file: it would be replaced; remove "
                                 "it or give another file name")
        check_writable_folder(option, p.parent, value=str(path))


def same_path(a, b) -> bool:
    """True when ``a`` and ``b`` name the same file (also through links or ``..``)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def _is_zip(p: Path) -> bool:
    try:
        with open(p, "rb") as fh:
            head = fh.read(2)
    except OSError:
        return False
    return head in (b"PK", b"")


def check_writable_folder(option: str, folder, value=None) -> Path:
    """Check that files can be written into ``folder`` (or, when it does not exist yet, that it can be made:
    no regular file on its path, its nearest existing parent writable); return ``folder``.

    Raises NotADirectoryError (a file on the path) or :class:`~gearbox_mbs.errors.ParameterError` (``option`` =
    ``value``, default the folder: cannot be written) before any work is done."""
    folder = Path(folder)
    existing = folder
    for cand in (folder, *folder.parents):
        if cand.exists():
            existing = cand
            break
    if not existing.is_dir():
        raise NotADirectoryError(20, f"{option} lies below a file, not a folder", str(existing))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".gearbox_mbs-write-test.", dir=existing)
    except OSError as err:
        where = "" if existing == folder else f" (in {str(existing)!r})"
        raise ParameterError(option, str(folder if value is None else value),
                             f"cannot be written: no file can be made in its folder{where}: "
                             f"{err.strerror or err}") from None
    os.close(fd)
    os.unlink(tmp)
    return folder


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete the temporary files the atomic writers of this module leave when the process is killed
    (``.<name>.<random>.tmp*`` in ``folder``); call only while no other process writes there (under a
    :class:`FolderLock`). Returns the removed paths."""
    removed = []
    for p in Path(folder).glob(".*.tmp*"):
        if p.is_file() and ".tmp" in p.name:
            p.unlink(missing_ok=True)
            removed.append(p)
    return removed


class FolderLock:
    """An exclusive lock on an output folder (``flock`` on the folder itself — no file is written; on Windows a
    ``.lock`` file, removed again): two runs writing one folder would mix their files. Released when the block
    ends or the process dies, also when it is killed.

    ``with FolderLock(folder, "--out"):`` raises :class:`~gearbox_mbs.errors.ParameterError` at once
    when another process (or another lock of this one) holds it."""

    def __init__(self, folder, option: str = "--out"):
        self.folder, self.option = Path(folder), option
        self._fd = None
        self._file = None

    def __enter__(self):
        self.folder.mkdir(parents=True, exist_ok=True)
        try:
            if os.name == "nt":
                import msvcrt
                self._file = self.folder / ".lock"
                self._fd = os.open(self._file, os.O_RDWR | os.O_CREAT)
                msvcrt.locking(self._fd, msvcrt.LK_NBLCK, 1)
            else:
                import fcntl
                self._fd = os.open(self.folder, os.O_RDONLY)
                fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None
            if err.errno not in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EACCES, errno.EDEADLK):
                return self      # a file system without such locks (some network mounts): no lock, as before
            raise ParameterError(self.option, str(self.folder), "is in use: another process (a sweep or a study) "
                                 "writes into it; wait for it to finish or give another folder") from None
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            os.close(self._fd)        # closing releases the lock
            self._fd = None
            if self._file is not None:
                try:
                    os.unlink(self._file)
                except OSError:
                    pass
        return False
