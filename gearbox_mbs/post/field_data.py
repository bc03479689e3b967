"""Read measured (or simulated) signals from common files into :class:`MeasuredSignal`.

Formats, chosen by extension; the sampling rate, the unit and the channel names are taken from the file
wherever it holds them:

- ``.csv`` / ``.txt`` / ``.tsv`` — columns (comma, semicolon, tab or whitespace separated, optional header,
  ``#`` comments). A column named ``time``/``t``/``time_s`` (case-insensitive, units in ``[..]`` or ``(..)``
  allowed) gives the sampling; otherwise pass ``fs_hz``. Units from the header (``acc [m/s^2]``).
- ``.wav`` — scipy.io.wavfile; channels ``ch0``, ``ch1`` …; integer PCM scaled to full scale (unit ``FS``).
- ``.mat`` — MATLAB v4/v5/v7 (scipy.io.loadmat). Channels are numeric vectors (matrices: one per column,
  ``data[j]``), also inside structs (``rec.data``; the struct's name is an alias when it holds one signal).
  In each namespace (the file or a struct): sampling from a ``time``/``t`` vector, a rate (``fs``, ``Fs``,
  ``fs_hz``, ``sample_rate`` …) or a step (``dt``, ``Ts``, ``increment`` …); the unit from a text
  ``unit``/``units`` (one per matrix column allowed) or ``<name>_unit``; channel names from a text
  ``name``/``names``/``labels``. A name stored twice (the stream allows it) is resolved by content: the copy
  holding a signal wins over an all-zero/constant one; different signals are kept as ``x``, ``x#2``.
- ``.uff`` / ``.unv`` — universal file data set 58 time responses (pyuff); names from ``id1``, unit from the
  ordinate axis label, the quantity from the ordinate data type.
- ``.tdms`` — NI TDMS (npTDMS); channels ``group/channel`` (or just ``channel`` if unique), sampling from
  the ``wf_increment`` property (or a time channel of the group), unit from ``unit_string``.
- ``.npz`` — our results file (docs/architecture.md: key ``time``, one array per channel, ``metadata`` JSON).

Every problem with a file — empty, unreadable, unknown channel, no sampling rate, non-uniform time — is
one :class:`ValueError` naming the file, the field and the valid options. Whatever the reader had to decide
(a repeated name, a library warning) is one line in :attr:`MeasuredSignal.notices`, not a Python warning.
:func:`unit_quantity` / :func:`to_si` know the usual units (N, kN, m/s², mm/s², g, m, mm, µm …).
"""

from __future__ import annotations

import csv
import io
import re
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from gearbox_mbs.io import load_npz
from gearbox_mbs.post.run_info import operating_point
from gearbox_mbs.post.signal import steady_window

__all__ = ["MeasuredSignal", "read_signal", "read_signals", "channel_names", "results_hints",
           "unit_quantity", "to_si", "SUPPORTED_EXTENSIONS"]

SUPPORTED_EXTENSIONS = (".csv", ".txt", ".tsv", ".wav", ".mat", ".uff", ".unv", ".tdms", ".npz")
_TIME_NAMES = ("time", "t", "time_s", "zeit", "times")
_FS_NAMES = ("fs", "fs_hz", "sample_rate", "samplerate", "sampling_rate", "sr", "rate")
#: unit of a results-file channel from its prefix (docs/architecture.md results contract)
_NPZ_UNITS = {"mesh_force": "N", "mesh_force_x": "N", "mesh_force_y": "N", "mesh_force_z": "N", "dte": "m",
              "bearing_force": "N", "housing_acc": "m/s^2", "speed": "rad/s", "torque": "N*m", "centre": "m"}
_UNIFORM_TOL = 0.01  # time steps may deviate by 1 % of the mean step (text files round the time column)


@dataclass(frozen=True, eq=False)
class MeasuredSignal:
    """One uniformly sampled channel.

    Attributes
    ----------
    name : str
        Channel name as found in the file.
    values : ndarray [unit]
        Samples (read-only float64 copy).
    fs_hz : float [Hz]
        Sampling rate.
    unit : str
        Physical unit of ``values`` ("" if the file does not say).
    t0_s : float [s]
        Time of the first sample.
    source : str
        File it came from.
    notices : tuple of str
        One line per thing the reader had to decide or the file's library warned about.
    quantity_hint : str
        Physical quantity the file states apart from the unit (UFF data type), e.g. "acceleration".
    """

    name: str
    values: np.ndarray
    fs_hz: float
    unit: str = ""
    t0_s: float = 0.0
    source: str = field(default="", compare=False)
    notices: tuple = field(default=(), compare=False)
    quantity_hint: str = field(default="", compare=False)

    def __post_init__(self):
        v = np.array(self.values, dtype=float).ravel()
        where = f"{self.source}: channel {self.name!r}" if self.source else f"channel {self.name!r}"
        if v.size < 2:
            raise ValueError(f"{where}: holds {v.size} samples; at least 2 are needed")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{where}: contains NaN or inf values ({int(np.sum(~np.isfinite(v)))} samples)")
        fs = float(self.fs_hz)
        if not np.isfinite(fs) or fs <= 0:
            raise ValueError(f"{where}: fs_hz = {self.fs_hz!r} is invalid: must be a finite number > 0 Hz")
        v.setflags(write=False)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "fs_hz", fs)

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return self.t0_s + np.arange(self.values.size) / self.fs_hz

    @property
    def duration_s(self) -> float:
        """Record length N/fs [s]."""
        return self.values.size / self.fs_hz

    def steady(self, t_start_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(times [s], samples [unit]) from ``t_start_s`` [s] on (:func:`gearbox_mbs.post.signal.steady_window`)."""
        x = steady_window(self.values, self.fs_hz, t_start_s, t0_s=self.t0_s)
        return self.t0_s + (self.values.size - x.size + np.arange(x.size)) / self.fs_hz, x

    @property
    def quantity(self) -> str:
        """Physical quantity ("force", "acceleration", …) from the unit, else the file's hint; "" if unknown."""
        q = unit_quantity(self.unit)
        return q[0] if q is not None else self.quantity_hint

    def scaled(self, factor: float, unit: str | None = None) -> "MeasuredSignal":
        """Copy with values × ``factor`` (e.g. 9.80665 to turn g into m/s²) and a new unit."""
        return MeasuredSignal(self.name, self.values * float(factor), self.fs_hz,
                              self.unit if unit is None else unit, self.t0_s, self.source, self.notices,
                              self.quantity_hint)


# ------------------------------------------------------------------------------------------------ helpers
def _fail(path, msg: str):
    raise ValueError(f"{path}: {msg}")


def _options(names) -> str:
    names = list(names)
    shown = ", ".join(repr(n) for n in names[:15])
    return shown + (f", … ({len(names) - 15} more)" if len(names) > 15 else "")


def _fs_from_time(path, t, label: str = "time") -> tuple[float, float]:
    t = np.asarray(t, dtype=float).ravel()
    if t.size < 2:
        _fail(path, f"{label} column has {t.size} values; at least 2 are needed")
    dt = np.diff(t)
    mean = (t[-1] - t[0]) / (t.size - 1)
    if not np.isfinite(mean) or mean <= 0:
        _fail(path, f"{label} is not increasing (first {t[0]!r}, last {t[-1]!r})")
    dev = np.max(np.abs(dt - mean))
    if dev > _UNIFORM_TOL * mean:
        _fail(path, f"{label} is not uniformly sampled (step deviates by {dev / mean:.1%} of the mean "
                    f"step {mean:g} s; allowed {_UNIFORM_TOL:.0%}); resample it first")
    return 1.0 / mean, float(t[0])


def _check_fs(path, fs_file: float | None, fs_arg: float | None) -> float:
    if fs_arg is not None:
        fs_arg = float(fs_arg)
        if not np.isfinite(fs_arg) or fs_arg <= 0:
            raise ValueError(f"fs_hz = {fs_arg!r} is invalid: must be a finite number > 0 Hz")
        if fs_file is not None and abs(fs_arg - fs_file) > 1e-3 * fs_file:
            _fail(path, f"given fs_hz = {fs_arg:g} Hz contradicts the file's sampling ({fs_file:g} Hz)")
        return fs_arg
    if fs_file is None:
        _fail(path, "missing sampling rate: the file has no time column/vector or rate; pass fs_hz (--fs HZ)")
    return fs_file


def _pick(path, names: list[str], channel, kind: str = "channel", aliases: dict | None = None) -> str:
    """Resolve ``channel`` (name, case-insensitive name, or integer index) among ``names``."""
    if not names:
        _fail(path, f"contains no {kind}s with signal data")
    if channel is None:
        if len(names) == 1:
            return names[0]
        _fail(path, f"has {len(names)} {kind}s; choose one ({kind}=NAME / --channel NAME): {_options(names)}")
    ch = str(channel)
    if ch in names:
        return ch
    low = {n.lower(): n for n in names}
    if ch.lower() in low:
        return low[ch.lower()]
    if aliases and ch.lower() in aliases:
        return aliases[ch.lower()]
    if re.fullmatch(r"\d+", ch) and int(ch) < len(names):
        return names[int(ch)]
    _fail(path, f"unknown {kind} {ch!r}; valid: {_options(names)}")


def _split_unit(header: str) -> tuple[str, str]:
    m = re.fullmatch(r"\s*(.*?)\s*[\[(]\s*(.*?)\s*[\])]\s*", header)
    return (m.group(1), m.group(2)) if m else (header.strip(), "")


# ------------------------------------------------------------------------------------------- units
#: unit spelling → (quantity, factor to SI, SI unit); matched as written, then in lower case
_UNITS = {
    "N": ("force", 1.0, "N"), "kN": ("force", 1e3, "N"), "lbf": ("force", 4.4482216152605, "N"),
    "m/s^2": ("acceleration", 1.0, "m/s^2"), "mm/s^2": ("acceleration", 1e-3, "m/s^2"),
    "g": ("acceleration", 9.80665, "m/s^2"), "g0": ("acceleration", 9.80665, "m/s^2"),
    "m/s": ("velocity", 1.0, "m/s"), "mm/s": ("velocity", 1e-3, "m/s"), "um/s": ("velocity", 1e-6, "m/s"),
    "m": ("displacement", 1.0, "m"), "mm": ("displacement", 1e-3, "m"), "um": ("displacement", 1e-6, "m"),
    "N*m": ("torque", 1.0, "N*m"), "Nm": ("torque", 1.0, "N*m"), "kN*m": ("torque", 1e3, "N*m"),
    "rad/s": ("angular velocity", 1.0, "rad/s"), "rpm": ("angular velocity", 2 * np.pi / 60, "rad/s"),
    "Pa": ("pressure", 1.0, "Pa"), "kPa": ("pressure", 1e3, "Pa"), "bar": ("pressure", 1e5, "Pa"),
    "V": ("voltage", 1.0, "V"), "mV": ("voltage", 1e-3, "V"),
}
_UNITS_LOWER = {k.lower(): v for k, v in _UNITS.items() if k not in ("Nm", "N")}   # "nm" is a nanometre
#: quantities whose amplitude says nothing physical without a calibration
_UNCALIBRATED = ("voltage", "full scale")


def _normal_unit(unit: str) -> str:
    u = str(unit).strip().replace("²", "^2").replace("·", "*").replace("µ", "u").replace("μ", "u")
    u = re.sub(r"\s+", "", u)
    return re.sub(r"/s2$", "/s^2", u)


def unit_quantity(unit: str) -> tuple[str, float, str] | None:
    """(quantity, factor to SI, SI unit) of a unit string (``"mm/s²"`` → ("acceleration", 1e-3, "m/s^2")), or
    None if it is not known. "FS" (full scale of a WAV file) is ("full scale", 1, "FS")."""
    u = _normal_unit(unit)
    if not u:
        return None
    if u.upper() == "FS":
        return ("full scale", 1.0, "FS")
    return _UNITS.get(u) or _UNITS_LOWER.get(u.lower())


def to_si(sig: MeasuredSignal) -> MeasuredSignal:
    """``sig`` in the SI unit of its quantity (mm/s² → m/s², g → m/s², kN → N …), with a notice; unchanged
    when it is SI already or its unit is not known."""
    q = unit_quantity(sig.unit)
    if q is None or q[1] == 1.0:
        return sig
    out = sig.scaled(q[1], q[2])
    return replace(out, notices=(*sig.notices, f"{sig.name}: {sig.unit} converted to {q[2]} (× {q[1]:g})"))


# ---------------------------------------------------------------------------------------------- readers
@dataclass
class _Channel:
    """One channel found in a file: values (or a loader of them), sampling, unit."""

    name: str
    values: object                      # ndarray, or a callable returning it
    fs_hz: float | None = None
    t0_s: float = 0.0
    unit: str = ""
    quantity: str = ""
    time_len: int | None = None         # length of the time vector the sampling came from, if any

    def array(self) -> np.ndarray:
        return np.asarray(self.values() if callable(self.values) else self.values)


@dataclass
class _Contents:
    """What a reader found: the channels, what to call them, notices."""

    channels: list
    kind: str = "channel"
    aliases: dict = field(default_factory=dict)
    notices: list = field(default_factory=list)
    default: str | None = None


class _Notices(warnings.catch_warnings):
    """Collect the warnings a library emits while reading as one-line notices."""

    def __init__(self, library: str):
        super().__init__(record=True)
        self.library = library

    def __enter__(self):
        self.log = super().__enter__()
        warnings.simplefilter("always")
        return self

    def lines(self) -> list[str]:
        out = []
        for w in self.log:
            first = str(w.message).strip().splitlines()[0] if str(w.message).strip() else type(w.message).__name__
            line = f"{self.library}: {first}"
            if line not in out:
                out.append(line)
        return out


def _scan_csv(path: Path, fs_hz) -> _Contents:
    text = path.read_text(encoding="utf-8-sig", errors="replace")   # tolerate a byte-order mark
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith(("#", "%"))]
    if not lines:
        _fail(path, "is empty (no data rows)")
    sample = "\n".join(lines[:20])
    delim = None
    for d in (";", "\t", ","):      # ';' first: European exports use ';' with decimal commas
        if d in sample:
            delim = d
            break
    if delim is None:
        rows = [ln.split() for ln in lines]
    else:
        rows = [[c.strip() for c in r] for r in csv.reader(io.StringIO("\n".join(lines)), delimiter=delim)]
    if delim in (";", "\t", None):   # decimal comma ("0,25") is unambiguous with these separators
        rows = [[c.replace(",", ".") if re.fullmatch(r"[-+]?\d*,\d+([eE][-+]?\d+)?", c) else c for c in r]
                for r in rows]

    def numeric(r):
        try:
            [float(c) for c in r]
            return True
        except ValueError:
            return False

    header = None if numeric(rows[0]) else rows[0]
    data_rows = rows[1:] if header is not None else rows
    if not data_rows:
        _fail(path, "has a header but no data rows")
    ncol = len(data_rows[0])
    if header is None:
        header = [f"col{j}" for j in range(ncol)]
    if len(header) != ncol:
        _fail(path, f"header has {len(header)} columns but the first data row has {ncol}")
    try:
        data = np.array([[float(c) for c in r] for r in data_rows], dtype=float)
    except ValueError:
        bad = next(i for i, r in enumerate(data_rows) if not numeric(r) or len(r) != ncol)
        _fail(path, f"data row {bad + 1} is not {ncol} numbers: {data_rows[bad]!r}")
    names, units = zip(*(_split_unit(h) for h in header))
    names = [n or f"col{j}" for j, n in enumerate(names)]
    tcol = next((j for j, n in enumerate(names) if n.lower() in _TIME_NAMES), None)
    fs_file, t0 = (None, 0.0)
    if tcol is not None:
        fs_file, t0 = _fs_from_time(path, data[:, tcol], f"time column {names[tcol]!r}")
    chans = [_Channel(n, data[:, j], fs_file, t0, units[j]) for j, n in enumerate(names) if j != tcol]
    return _Contents(_unique(chans), "column", {h.lower(): n for h, n in zip(header, names)})


def _unique(chans: list, notices: list | None = None) -> list:
    """Channels with distinct names: repeated names get ``#2``, ``#3`` … (with a notice)."""
    seen: dict[str, int] = {}
    out = []
    for c in chans:
        k = seen.get(c.name, 0) + 1
        seen[c.name] = k
        if k > 1:
            new = f"{c.name}#{k}"
            if notices is not None:
                notices.append(f"name {c.name!r} appears {k}× in the file: this one is read as {new!r}")
            c = replace(c, name=new)
        out.append(c)
    return out


def _scan_wav(path: Path, fs_hz) -> _Contents:
    import scipy.io.wavfile
    with _Notices("scipy.io.wavfile") as log:
        try:
            rate, data = scipy.io.wavfile.read(path)
        except Exception as err:  # scipy raises ValueError, EOFError or worse on malformed headers
            _fail(path, f"is not a readable WAV file ({type(err).__name__}: {err})")
    data = np.asarray(data)
    if data.ndim == 1:
        data = data[:, None]
    if data.shape[0] == 0:
        _fail(path, "is empty (no samples)")
    if np.issubdtype(data.dtype, np.integer):
        if data.dtype == np.uint8:
            vals, unit = (data.astype(float) - 128.0) / 128.0, "FS"
        else:
            vals, unit = data.astype(float) / float(2 ** (8 * data.dtype.itemsize - 1)), "FS"
    else:
        vals, unit = data.astype(float), ""
    chans = [_Channel(f"ch{j}", vals[:, j], float(rate), 0.0, unit) for j in range(vals.shape[1])]
    return _Contents(chans, "channel", notices=log.lines())


#: names of MATLAB variables/struct fields that hold the sampling rate [Hz], the step [s], a unit, names
_FS_FIELDS = (*_FS_NAMES, "samplingrate_hz", "sampling_frequency", "samplingfrequency", "fsample")
_DT_FIELDS = ("dt", "ts", "sample_time", "sampletime", "time_step", "increment", "delta_t", "x_increment")
_UNIT_FIELDS = ("unit", "units", "unit_string", "yunit", "y_unit", "eu")
_NAME_FIELDS = ("name", "names", "label", "labels", "channel_names", "channelnames", "channels", "description")


def _text(v) -> str | None:
    a = np.asarray(v)
    if a.dtype.kind in "US" and a.size == 1:
        return str(a.item()).strip()
    return None


def _texts(v) -> list[str] | None:
    a = np.asarray(v, dtype=object).ravel()
    out = [_text(e) for e in a]
    return out if out and all(o is not None for o in out) else None


def _mat_entries(path: Path, log: _Notices) -> list[tuple[str, object]]:
    """Top-level (name, value) of a .mat file, every copy of a repeated name included."""
    import scipy.io
    kw = dict(squeeze_me=True, struct_as_record=False)
    try:
        m = scipy.io.loadmat(path, **kw)
    except NotImplementedError:
        _fail(path, "is a MATLAB v7.3 (HDF5) file, which is not supported; save it with -v7 or -v6")
    except Exception as err:  # MatReadError, ValueError, TypeError … on files that are not .mat
        _fail(path, f"is not a readable MATLAB .mat file ({type(err).__name__}: {err})")
    entries = [(k, v) for k, v in m.items() if not k.startswith("__")]
    if any("Duplicate variable name" in str(w.message) for w in log.log):
        try:    # split the stream into one file per variable, so that every copy can be read
            with open(path, "rb") as fh:
                entries = []
                for name, bio in scipy.io.matlab.varmats_from_mat(fh):
                    entries += [(k, v) for k, v in scipy.io.loadmat(bio, **kw).items() if not k.startswith("__")]
        except Exception:   # v4 files cannot be split: keep what loadmat gave
            pass
        log.log[:] = [w for w in log.log if "Duplicate variable name" not in str(w.message)]
    return entries


def _scan_mat(path: Path, fs_hz) -> _Contents:
    notices: list[str] = []
    with _Notices("scipy.io.loadmat") as log:
        entries = _mat_entries(path, log)
    notices += log.lines()
    if not entries:
        _fail(path, "is empty (no variables)")
    entries = _resolve_duplicates(path, entries, notices)
    chans, aliases = [], {}
    _mat_group(path, "", entries, chans, aliases, None, "")
    return _Contents(_unique(chans, notices), "variable", aliases, notices)


def _resolve_duplicates(path, entries, notices):
    """Repeated top-level names: the copies holding a signal win over empty/constant ones (with a notice); if
    several hold different signals, all are kept (named ``x``, ``x#2`` …)."""
    by: dict[str, list] = {}
    for k, v in entries:
        by.setdefault(k, []).append(v)
    out = []
    for k, vs in by.items():
        if len(vs) == 1:
            out.append((k, vs[0]))
            continue

        def content(v):
            a = np.asarray(v)
            return np.issubdtype(a.dtype, np.number) and a.size >= 2 and np.ptp(a.astype(float)) > 0
        live = [v for v in vs if content(v)]
        if len(live) == 1:
            why = ", ".join(_describe(v) for v in vs if v is not live[0])
            notices.append(f"variable {k!r} appears {len(vs)}× in the file; the one holding a signal is read "
                           f"(the other{'s' if len(vs) > 2 else ''}: {why})")
            out.append((k, live[0]))
        else:
            keep = live or vs[-1:]
            if len(keep) > 1:
                notices.append(f"variable {k!r} appears {len(vs)}× in the file with different signals: read as "
                               + ", ".join(repr(k if i == 0 else f"{k}#{i + 1}") for i in range(len(keep))))
            out += [(k, v) for v in keep]
    return out


def _describe(v) -> str:
    a = np.asarray(v)
    if not np.issubdtype(a.dtype, np.number):
        return f"{a.dtype.kind}-type"
    if a.size and not np.any(a):
        return f"all zeros ({a.size} values)"
    return f"constant ({a.size} values)" if a.size else "empty"


def _mat_group(path, prefix, items, chans, aliases, fs_parent, unit_parent):
    """Channels of one MATLAB namespace (the file, or a struct): numeric vectors/matrices; the sampling from a
    time vector, a rate or a step; units and names from text fields, also per channel (``acc_unit``)."""
    low = {k.lower(): k for k, _ in items}
    val = dict(items)
    used = set()
    fs, t0, tlen = fs_parent, 0.0, None
    tkey = next((low[n] for n in _TIME_NAMES if n in low), None)
    fkey = next((low[n] for n in _FS_FIELDS if n in low), None)
    dkey = next((low[n] for n in _DT_FIELDS if n in low), None)
    where = f"{prefix}" if prefix else ""
    if fkey is not None:
        fv = np.asarray(val[fkey], dtype=float) if np.asarray(val[fkey]).dtype.kind in "fiu" else np.array([])
        if fv.size != 1:
            _fail(path, f"sampling-rate variable {where + fkey!r} must be a scalar, got shape {fv.shape}")
        fs = float(fv)
        used.add(fkey)
    elif dkey is not None and np.asarray(val[dkey]).size == 1 and np.asarray(val[dkey]).dtype.kind in "fiu":
        dt = float(np.asarray(val[dkey], dtype=float))
        if dt > 0:
            fs = 1.0 / dt
            used.add(dkey)
    if tkey is not None and np.asarray(val[tkey]).dtype.kind in "fiu" and np.asarray(val[tkey]).size >= 2:
        f_t, t0 = _fs_from_time(path, val[tkey], f"time vector {where + tkey!r}")
        if fkey is not None and abs(f_t - fs) > 1e-3 * fs:
            _fail(path, f"{where + fkey!r} = {fs:g} Hz contradicts the time vector {where + tkey!r} ({f_t:g} Hz)")
        fs, tlen = f_t, np.asarray(val[tkey]).size
        used.add(tkey)
    ukey = next((low[n] for n in _UNIT_FIELDS if n in low), None)
    units = _texts(val[ukey]) if ukey is not None else None
    nkey = next((low[n] for n in _NAME_FIELDS if n in low), None)
    names = _texts(val[nkey]) if nkey is not None else None
    used.update(k for k in (ukey, nkey) if k is not None)
    unit = units[0] if units and len(units) == 1 else unit_parent
    data = [(k, v) for k, v in items if k not in used and not k.lower().endswith(("_unit", "_units"))]
    n_data = sum(1 for _, v in data if np.issubdtype(np.asarray(v).dtype, np.number) and np.asarray(v).size >= 2)
    for k, v in data:
        if hasattr(v, "_fieldnames"):          # a struct: its fields are a namespace of their own
            _mat_group(path, f"{prefix}{k}.", [(f, getattr(v, f)) for f in v._fieldnames], chans, aliases, fs, unit)
            continue
        a = np.asarray(v)
        if not (np.issubdtype(a.dtype, np.number) and a.size >= 2):
            continue
        own = _text(val.get(f"{k}_unit", val.get(f"{k}_units"))) if (f"{k}_unit" in val or f"{k}_units" in val) \
            else None
        full = prefix + k
        if a.ndim == 1:
            chans.append(_Channel(full, a, fs, t0, own or unit, time_len=tlen))
            if names and len(names) == 1 and n_data == 1:
                aliases[names[0].lower()] = full
            if prefix and n_data == 1:
                aliases[prefix[:-1].lower()] = full
        elif a.ndim == 2:
            cols = a if a.shape[0] >= a.shape[1] else a.T
            col_units = units if units and len(units) == cols.shape[1] else None
            for j in range(cols.shape[1]):
                cname = f"{full}[{j}]"
                chans.append(_Channel(cname, cols[:, j], fs, t0, own or (col_units[j] if col_units else unit),
                                      time_len=tlen))
                if names and len(names) == cols.shape[1] and n_data == 1:
                    aliases[names[j].lower()] = cname


def _lazy(module: str, extra: str = "field"):
    import importlib
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ValueError(f"reading this format needs the optional package {module!r}: "
                         f"pip install 'gearbox_mbs[{extra}]'") from None


#: UFF data set 58 ordinate specific data type → quantity
_UFF_QUANTITY = {8: "displacement", 11: "velocity", 12: "acceleration", 9: "force", 13: "force", 15: "pressure"}


def _scan_uff(path: Path, fs_hz) -> _Contents:
    pyuff = _lazy("pyuff")
    with _Notices("pyuff") as log:
        try:
            u = pyuff.UFF(str(path))
            types = list(u.get_set_types())
        except Exception as err:  # pyuff raises bare Exceptions on malformed files
            _fail(path, f"is not a readable UFF file ({err})")
        if not types:
            _fail(path, "is empty (no UFF data sets)")
        idx58 = [i for i, t in enumerate(types) if int(t) == 58]
        if not idx58:
            _fail(path, f"has no data set 58 (function at nodal DOF); found types {sorted(set(map(int, types)))}")
        sets = []
        for i in idx58:
            s = u.read_sets(i)
            if int(s.get("func_type", -1)) in (0, 1) and not np.iscomplexobj(s["data"]):
                sets.append(s)
    if not sets:
        _fail(path, "has no real time-response data set 58 (func_type 1)")
    notices = log.lines()
    chans, names = [], []
    for j, s in enumerate(sets):
        nm = str(s.get("id1", "")).strip()
        if not nm or nm.upper() == "NONE" or nm in names:
            nm = f"{str(s.get('rsp_ent_name', 'set')).strip()}:{s.get('rsp_node', j)}:{s.get('rsp_dir', 0)}"
        if nm in names:
            nm = f"set{j}"
        names.append(nm)
        if int(s.get("abscissa_spacing", 1)) == 1 and float(s.get("abscissa_inc", 0)) > 0:
            fs_file, t0 = 1.0 / float(s["abscissa_inc"]), float(s.get("abscissa_min", 0.0))
        else:
            fs_file, t0 = _fs_from_time(path, s["x"], f"abscissa of {nm!r}")
        unit = str(s.get("ordinate_axis_units_lab", "")).strip()
        unit = "" if unit.upper() == "NONE" else unit
        quantity = _UFF_QUANTITY.get(int(s.get("ordinate_spec_data_type", 0) or 0), "")
        chans.append(_Channel(nm, np.asarray(s["data"], float), fs_file, t0, unit, quantity))
    return _Contents(chans, "data set", notices=notices)


def _scan_tdms(path: Path, fs_hz) -> _Contents:
    nptdms = _lazy("nptdms")
    with _Notices("npTDMS") as log:
        try:
            f = nptdms.TdmsFile.read(str(path))
        except Exception as err:  # npTDMS raises ValueError/KeyError/struct.error on bad files
            _fail(path, f"is not a readable TDMS file ({err})")
        found = {}
        for g in f.groups():
            for c in g.channels():
                if len(c) > 0 and np.issubdtype(np.asarray(c[:1]).dtype, np.number):
                    found[f"{g.name}/{c.name}"] = c
    if not found:
        _fail(path, "is empty (no numeric channels)")
    names = list(found)
    short = {}
    for n in names:
        short.setdefault(n.split("/", 1)[1].lower(), []).append(n)
    aliases = {k: v[0] for k, v in short.items() if len(v) == 1}
    time_like = [n for n in names if n.split("/", 1)[1].lower() in _TIME_NAMES]
    chans = []
    for n in names:
        if n in time_like:
            continue
        c = found[n]
        props = c.properties
        fs_file, t0, tlen = None, 0.0, None
        if "wf_increment" in props and float(props["wf_increment"]) > 0:
            fs_file, t0 = 1.0 / float(props["wf_increment"]), float(props.get("wf_start_offset", 0.0))
        else:
            grp = n.split("/", 1)[0]
            tn = next((m for m in time_like if m.split("/", 1)[0] == grp), None)
            if tn is not None:
                fs_file, t0 = _fs_from_time(path, found[tn][:], f"time channel {tn!r}")
                tlen = len(found[tn])
        unit = str(props.get("unit_string", props.get("NI_UnitDescription", ""))).strip()
        chans.append(_Channel(n, (lambda c=c: c[:]), fs_file, t0, unit, time_len=tlen))
    return _Contents(chans, "channel", aliases, log.lines())


def _npz_unit(name: str) -> str:
    return _NPZ_UNITS.get(name.split(".", 1)[0], "")


def _npz_default(names: list[str]) -> str | None:
    for prefix in ("housing_acc.", "mesh_force."):
        hits = sorted(n for n in names if n.startswith(prefix))
        if hits:
            return hits[0]
    return None


def _scan_npz(path: Path, fs_hz) -> _Contents:
    import zipfile

    if not zipfile.is_zipfile(path):
        _fail(path, "is not an .npz file (not a zip archive)")
    try:
        arrays, meta = load_npz(path)
    except (ValueError, OSError, EOFError) as err:
        _fail(path, f"is not a readable results file (.npz without pickles) ({err})")
    if not arrays:
        _fail(path, "is empty (no arrays)")
    if "time" not in arrays:
        _fail(path, f"has no 'time' array (results contract: key 'time' plus channels); found {_options(arrays)}")
    t = np.asarray(arrays["time"], dtype=float).ravel()
    names = [k for k, v in arrays.items() if k != "time" and np.asarray(v).ndim == 1
             and np.asarray(v).size == t.size and np.issubdtype(np.asarray(v).dtype, np.number)]
    if not names:
        _fail(path, "contains no channels with signal data")
    fs_file, t0 = _fs_from_time(path, t, "time")
    chans = [_Channel(n, arrays[n], fs_file, t0, _npz_unit(n)) for n in names]
    return _Contents(chans, "channel", default=_npz_default(names) if len(names) > 1 else None)


_SCANNERS = {".csv": _scan_csv, ".txt": _scan_csv, ".tsv": _scan_csv, ".wav": _scan_wav, ".mat": _scan_mat,
             ".uff": _scan_uff, ".unv": _scan_uff, ".tdms": _scan_tdms, ".npz": _scan_npz}


def _contents(path) -> tuple[Path, _Contents]:
    path = Path(path)
    ext = path.suffix.lower()
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a signal file")
    if ext not in _SCANNERS:
        raise ValueError(f"{path}: unsupported file type {ext or '(none)'!r}; supported: "
                         f"{', '.join(SUPPORTED_EXTENSIONS)}")
    if not path.exists():
        raise FileNotFoundError(2, "No such file", str(path))
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: is empty (0 bytes)")
    return path, _SCANNERS[ext](path, None)


def _signal(path: Path, got: _Contents, channel, fs_hz) -> MeasuredSignal:
    names = [c.name for c in got.channels]
    if channel is None and got.default is not None:
        channel = got.default
    name = _pick(path, names, channel, got.kind, got.aliases)
    ch = got.channels[names.index(name)]
    vals = ch.array()
    if np.iscomplexobj(vals):
        _fail(path, f"{got.kind} {name!r} is complex; a measured time signal must be real")
    fs = _check_fs(path, ch.fs_hz, fs_hz)
    if ch.time_len is not None and ch.time_len != vals.size:
        _fail(path, f"time vector has {ch.time_len} values but {name!r} has {vals.size}")
    return MeasuredSignal(name, vals, fs, ch.unit, ch.t0_s, str(path), tuple(got.notices), ch.quantity)


def channel_names(path) -> list[str]:
    """Names of the signal channels in ``path`` (any supported format), in file order."""
    return [c.name for c in _contents(path)[1].channels]


def read_signal(path, channel: str | int | None = None, fs_hz: float | None = None) -> MeasuredSignal:
    """Read one channel of a measured or simulated signal.

    Parameters
    ----------
    path : str or Path
        File; the format follows from its extension (see module docstring).
    channel : str or int, optional
        Column/variable/channel name (case-insensitive) or index; may be omitted when the file holds one
        signal (results files default to the first ``housing_acc.*``, else ``mesh_force.*`` channel).
    fs_hz : float [Hz], optional
        Sampling rate, required when the file does not carry one (CSV with values only, bare .mat
        vectors); checked against the file's own sampling if both exist.

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        Empty or unreadable file, unknown channel, missing/contradicting sampling rate, non-uniform time.
    """
    if fs_hz is not None:
        fs_hz = float(fs_hz)
        if not np.isfinite(fs_hz) or fs_hz <= 0:
            raise ValueError(f"fs_hz = {fs_hz!r} is invalid: must be a finite number > 0 Hz")
    path, got = _contents(path)
    return _signal(path, got, channel, fs_hz)


def read_signals(path, channels=None, fs_hz: float | None = None) -> list[MeasuredSignal]:
    """Read several channels of one file at once (``channels``: names/indices; default: all of them)."""
    path, got = _contents(path)
    names = [c.name for c in got.channels] if channels is None else list(channels)
    return [_signal(path, got, c, fs_hz) for c in names]


def results_hints(path) -> dict:
    """Operating point stored in a results file's metadata (empty for other files).

    Returns
    -------
    dict with, where the metadata has them: ``mesh_frequency_hz`` [Hz], ``speed_rpm`` [1/min] of the drive
    shaft, ``shaft_frequencies_hz`` {"f1": drive shaft, "f2", … the others in the order of
    ``shaft_speed_ratios``} [Hz], ``shaft_names`` {"f1": "input", …} and ``t_steady_s`` [s] (start of the
    steady-state window).
    """
    path = Path(path)
    if path.suffix.lower() != ".npz" or not path.is_file():
        return {}
    try:
        _, meta = load_npz(path)
    except Exception:  # not ours: read_signal reports the real problem
        return {}
    return operating_point(meta)

