"""Simulation results: channels on one time grid, metadata, status and statistics; npz round trip."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gearbox_mbs.errors import check_choice
from gearbox_mbs.io import load_npz, save_npz_atomic
from gearbox_mbs.post import plotting, signal as sig
from gearbox_mbs.post.run_info import RunInfo, operating_point

#: 'ok': the run reached its end time; 'failed': the solver stopped (data up to the time reached);
#: 'interrupted': stopped by the user (Ctrl-C / SIGINT) — data up to the time reached
STATUSES = ("ok", "failed", "interrupted")
#: unit of a channel from its prefix (the results-file contract, docs/architecture.md)
CHANNEL_UNITS = {"mesh_force": "N", "mesh_force_x": "N", "mesh_force_y": "N", "mesh_force_z": "N", "dte": "m",
                 "bearing_force": "N", "housing_acc": "m/s^2", "speed": "rad/s", "torque": "N*m", "centre": "m",
                 "contact_fraction": "-", "friction_force": "N", "contact_force": "N"}


@dataclass
class Results:
    """Output of :meth:`gearbox_mbs.simulation.Simulation.run`.

    Attributes
    ----------
    time : (N,) [s]
    channels : name → (N,) array, names and units as in the results-file contract of docs/architecture.md (``mesh_force.<pair>.<L|R>`` [N],
        ``mesh_force_<x|y|z>.<pair>.<L|R>`` [N], ``dte.<pair>.<L|R>`` [m], ``bearing_force.<b>.<x|y|z>`` [N]
        (force of the shaft on the housing), ``speed.<shaft>`` [rad/s], ``torque.<shaft>`` [N·m] (drive
        torque on the drive shaft, load torque on the load shaft, about +z), ``centre.<gear>.<L|R>.<x|y|z>``
        [m] (displacement of the half centre from its nominal position; z = axial shuttle), ``contact_fraction.<pair>.<L|R>``
        [-] (share of slices in drive-flank contact), ``housing_acc.<sensor>.<x|y|z>`` [m/s²])
    metadata : JSON-able dict (parameters, scenario, solver, versions, seed, message, …); its contract keys
        typed: :attr:`info`
    status : 'ok', 'failed' or 'interrupted' (failed and interrupted runs keep the data up to the time reached)
    stats : {'steps', 'newton_iterations', 'wall_s', …}
    """

    time: np.ndarray
    channels: dict
    metadata: dict = field(default_factory=dict)
    status: str = "ok"
    stats: dict = field(default_factory=dict)

    def __post_init__(self):
        check_choice("status", self.status, STATUSES)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def info(self) -> RunInfo:
        """The metadata's contract keys, typed (:class:`RunInfo`); ``status`` is this object's."""
        return RunInfo.from_metadata({**self.metadata, "status": self.status})

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"no channel {name!r}; available: {sorted(self.channels)}") from None

    def window(self, t_start: float | None = None, t_end: float | None = None) -> np.ndarray:
        """Boolean mask of ``time`` in [t_start, t_end] [s] (default: the steady-state window)."""
        if t_start is None:
            t_start = self.info.steady_start_s or 0.0
        t_end = self.time[-1] if t_end is None else t_end
        return (self.time >= t_start - 1e-12) & (self.time <= t_end + 1e-12)

    def mean(self, name: str, t_start: float | None = None) -> float:
        """Mean of a channel over the steady-state window (or from ``t_start`` [s])."""
        return float(np.mean(self[name][self.window(t_start)]))

    def unit(self, name: str) -> str:
        """Unit of a channel (``""`` when its prefix is not one of the contract's)."""
        return CHANNEL_UNITS.get(name.split(".", 1)[0], "")

    def spectrum(self, channel: str, *, t_start: float | None = None, window: str = "hann", n_peaks: int = 20,
                 threshold_db: float = 50.0, fmax_hz: float | None = None) -> dict:
        """Steady-state amplitude spectrum of one channel, its lines labelled (``1xGMF``, ``1xGMF+1xf2``, …).

        Parameters
        ----------
        channel : channel name, e.g. ``"mesh_force.pinion-gear.L"``
        t_start : start of the analysed window [s] (default: the scenario's steady-state start)
        window : scipy.signal window name; n_peaks : lines reported [-]
        threshold_db : ignore lines this far below the largest [dB]; fmax_hz : upper search frequency [Hz]

        Returns
        -------
        dict: ``frequency_hz`` (array) [Hz], ``amplitude`` (array) [unit of the channel], ``unit``, ``df_hz``
        [Hz], ``t_start_s`` [s], ``mesh_frequency_hz`` [Hz] (or None), ``peaks`` — a list of
        {``frequency_hz``, ``amplitude``, ``label``, ``phase_rad``} (label None for unexplained lines),
        ``status`` (the run's; a run that is not 'ok' also gives a one-line warning: its record ends early).
        """

        if not self.ok:
            import warnings
            why = self.metadata.get("message") or "no message"
            t_last = float(self.time[-1]) if len(self.time) else 0.0
            warnings.warn(f"spectrum of a run with status {self.status!r} ({why}): the record ends at "
                          f"t = {t_last:.4g} s", RuntimeWarning, stacklevel=2)
        op = operating_point(self.metadata)
        t0 = op.get("t_steady_s", float(self.time[0])) if t_start is None else float(t_start)
        fs = 1.0 / float(self.time[1] - self.time[0])
        x = sig.steady_window(self[channel], fs, t0, t0_s=float(self.time[0]))
        spec = sig.amplitude_spectrum(x, fs, window)
        peaks = sig.find_peaks(spec, n_peaks=n_peaks, threshold_db=threshold_db, fmax_hz=fmax_hz)
        gmf = op.get("mesh_frequency_hz")
        if gmf:
            peaks = sig.label_peaks(peaks, gmf, op.get("shaft_frequencies_hz"), df_hz=spec.df_hz)
        return {"channel": channel, "unit": self.unit(channel), "frequency_hz": spec.frequency_hz,
                "amplitude": spec.amplitude, "df_hz": spec.df_hz, "t_start_s": t0, "mesh_frequency_hz": gmf,
                "peaks": [p.as_dict() for p in peaks], "status": self.status}

    def plot(self, channels, *, kind: str = "time", **options):
        """Figure of one or more channels (matplotlib; never shown).

        Parameters
        ----------
        channels : a channel name or a list of them (same unit)
        kind : ``"time"`` (time histories, :func:`gearbox_mbs.post.plotting.results_time_figure`) or
            ``"spectrum"`` (labelled steady-state spectra, :func:`gearbox_mbs.post.plotting.results_spectra_figure`)
        options : passed to that function (``t_start``/``t_end`` [s]; ``fmax_hz`` [Hz], ``time_trace``, ``ax`` …)
        """

        kind = check_choice("kind", kind, ("time", "spectrum"))
        names = [channels] if isinstance(channels, str) else list(channels)
        for n in names:
            self[n]          # an unknown name: KeyError listing the channels, before any figure is made
        options.setdefault("unit", self.unit(names[0]))
        draw = plotting.results_time_figure if kind == "time" else plotting.results_spectra_figure
        return draw(self, names, **options)

    def save(self, path) -> str:
        """Write the ``.npz`` results file (atomic, no pickles)."""
        meta = dict(self.metadata)
        meta["status"] = self.status
        meta["stats"] = self.stats
        arrays = {"time": self.time, **self.channels}
        return str(save_npz_atomic(path, arrays, meta))

    @classmethod
    def load(cls, path) -> "Results":
        arrays, meta = load_npz(path)
        t = arrays.pop("time")
        return cls(time=t, channels=arrays, metadata=meta, status=meta.get("status", "ok"),
                   stats=meta.get("stats", {}))
