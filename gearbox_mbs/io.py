"""Atomic file output (temp file + rename) for results, tables and JSON; no pickles anywhere."""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path

import numpy as np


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
    """Write ``arrays`` (name → ndarray) and a JSON ``metadata`` string to ``path`` atomically."""
    data = {k: np.asarray(v) for k, v in arrays.items()}
    if metadata is not None:
        data["metadata"] = np.array(json.dumps(metadata, default=_json_default))
    return _atomic(path, lambda fh: np.savez(fh, **data))


def load_npz(path) -> tuple[dict, dict]:
    """Read a results file → (arrays without ``metadata``, metadata dict)."""
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files if k != "metadata"}
        meta = json.loads(str(f["metadata"])) if "metadata" in f.files else {}
    return arrays, meta


def save_json_atomic(path, obj) -> Path:
    """Write ``obj`` as indented JSON atomically."""
    text = json.dumps(obj, indent=2, default=_json_default).encode()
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


def check_output_paths(**paths) -> None:
    """Refuse, before any work, output files that cannot be written: ``option name → path`` (None: not asked
    for). A folder or a path below a regular file raises the OSError the atomic writers of this module would
    raise only after the computation — and after an earlier output had been written (the CLI turns it
    into one line and exit 2)."""
    for option, path in paths.items():
        if path is None:
            continue
        p = Path(path)
        if p.is_dir():
            raise IsADirectoryError(21, f"{option} is a folder (give a file name)", str(p))
        for parent in p.parents:
            if parent.exists():
                if not parent.is_dir():
                    raise NotADirectoryError(20, f"{option} lies below a file, not a folder", str(parent))
                break
