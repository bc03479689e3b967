"""Campbell diagram of the whole gearbox: natural frequencies against speed and the critical speeds.

At each drive speed Ω the modes of the system linearised about the loaded static state
(:func:`gearbox_mbs.frequency.modes.modes_at`: gyroscopic matrix scaled with Ω, mean loaded mesh stiffness);
modes are followed from speed to speed by their shapes (modal assurance criterion |φ_aᴴ φ_b|² /
(|φ_a|² |φ_b|²), best one-to-one assignment), not by their rank. A *crossing* is where a mode's frequency
meets an excitation order f = o · n/60 (n the drive speed [rpm]; orders: the GMF harmonics 1–4 of every mesh,
z_p |r_p| h per drive revolution, and the first order of every shaft, |r_s|) — a critical speed; its
frequency and speed are interpolated linearly between the two speeds that bracket it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import check_int, check_real, ParameterError
from gearbox_mbs.frequency.harmonic import shaft_labels
from gearbox_mbs.frequency.linearisation import exact_ratios, mesh_periods
from gearbox_mbs.frequency.modes import modes_at


def excitation_orders(model, n_harmonics: int = 4) -> list:
    """(label, order per drive revolution) of the GMF harmonics of every mesh and the first shaft orders of the
    linear model ``model``."""

    train = model.train
    out = []
    periods = mesh_periods(train)
    many = len(train.meshes) > 1
    for m in train.meshes:
        for h in range(1, n_harmonics + 1):
            out.append((f"{h}xGMF" + (f" {m.name}" if many else ""), float(h / periods[m.name])))
    labels = shaft_labels(model)
    for sh, r in exact_ratios(train).items():
        out.append((f"1x{labels[sh]} ({sh})", float(abs(r))))
    return out


def _mac(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """MAC matrix (columns of A × columns of B) of complex shapes."""
    num = np.abs(A.conj().T @ B) ** 2
    return num / np.outer(np.sum(np.abs(A) ** 2, axis=0), np.sum(np.abs(B) ** 2, axis=0))


@dataclass
class Campbell:
    """Frequencies against speed.

    Attributes
    ----------
    speed_rpm : (n_s,) [1/min]; f_hz : (n_s, m) tracked damped natural frequencies [Hz] (NaN where a mode left the
    computed set); damping_ratio : (n_s, m) [-]; dominant : (n_s, m) dominant component (energy share) per mode;
    orders : list of (label, order); crossings : list of dicts (see :func:`campbell`)
    """

    speed_rpm: np.ndarray
    f_hz: np.ndarray
    damping_ratio: np.ndarray
    dominant: list
    orders: list
    crossings: list

    def as_dict(self) -> dict:
        """The JSON contract of ``gearbox-mbs campbell``."""
        return dict(speed_rpm=self.speed_rpm.tolist(), f_hz=self.f_hz.tolist(),
                    damping_ratio=self.damping_ratio.tolist(), crossings=self.crossings,
                    orders=[dict(label=lab, order=o) for lab, o in self.orders],
                    dominant=self.dominant)


def track_modes(modes_fn, speeds_rpm, n_modes: int):
    """Follow ``n_modes`` modes over increasing speeds by their shapes.

    Parameters
    ----------
    modes_fn : ``(speed_rpm [1/min], n) -> Modes`` (:class:`~gearbox_mbs.frequency.modes.Modes`)
    speeds_rpm : increasing speeds [1/min]; n_modes : modes followed [-] (a few more are computed at each speed
        so that a followed mode can be matched when others cross it)

    Returns ``(f_hz, damping_ratio, info)``: (n_s, n_modes) arrays and per speed and mode the tuple
    (dominant component, its energy share, largest kinetic share's component, largest strain share's component).
    """
    from scipy.optimize import linear_sum_assignment

    extra = n_modes + max(4, n_modes // 4)
    F = np.full((len(speeds_rpm), n_modes), np.nan)
    Z = np.full_like(F, np.nan)
    info = [[None] * n_modes for _ in speeds_rpm]
    prev = None
    for i, rpm in enumerate(speeds_rpm):
        md = modes_fn(float(rpm), extra)
        dom, moving, spring = md.dominant(), md.dominant("kinetic"), md.dominant("strain")
        if prev is None:
            rows = cols = np.arange(min(n_modes, len(md.f_hz)))
        else:
            rows, cols = linear_sum_assignment(1.0 - _mac(prev, md.shapes))
        shapes = np.zeros((md.shapes.shape[0], n_modes), complex) if prev is None else prev.copy()
        for j, c in zip(rows, cols):
            F[i, j], Z[i, j] = md.f_hz[c], md.damping_ratio[c]
            info[i][j] = (dom[c][0], dom[c][1], moving[c][0], spring[c][0])
            shapes[:, j] = md.shapes[:, c]
        prev = shapes
    return F, Z, info


def find_crossings(speeds_rpm, f_hz, damping_ratio, info, orders) -> list:
    """Speeds where a followed mode's frequency meets an excitation order (linear interpolation between the
    bracketing speeds); ``orders`` (label, order per drive revolution); ``info`` as :func:`track_modes`."""
    speeds = np.asarray(speeds_rpm, float)
    out = []
    for label, o in orders:
        line = o * speeds / 60.0
        for j in range(f_hz.shape[1]):
            g = f_hz[:, j] - line
            for i in range(len(speeds) - 1):
                if not (np.isfinite(g[i]) and np.isfinite(g[i + 1])) or g[i] * g[i + 1] > 0 or g[i] == g[i + 1]:
                    continue
                if g[i] == 0 and i > 0:          # counted at the end of the previous interval
                    continue
                a = g[i] / (g[i] - g[i + 1])
                rpm = speeds[i] + a * (speeds[i + 1] - speeds[i])
                k = i if a < 0.5 else i + 1
                best, share, moving, spring = info[k][j]
                out.append(dict(excitation=label, order=o, mode=j, speed_rpm=float(rpm), f_hz=float(o * rpm / 60.0),
                                damping_ratio=float(damping_ratio[k, j]), dominant=best, share=float(share),
                                moving=moving, spring=spring))
    out.sort(key=lambda c: (c["speed_rpm"], c["f_hz"]))
    return out


def campbell(state, speeds_rpm, n_modes: int = 20, n_harmonics: int = 4) -> Campbell:
    """Campbell diagram of the gearbox linearised about ``state`` over ``speeds_rpm`` [1/min].

    Parameters
    ----------
    state : :class:`~gearbox_mbs.frequency.linearisation.LoadedState`
    speeds_rpm : increasing drive speeds [1/min] (≥ 0)
    n_modes : modes followed [-]
    n_harmonics : GMF harmonics among the excitation orders [-]

    Returns :class:`Campbell`; each crossing: ``excitation`` (label), ``order``, ``mode`` (index),
    ``speed_rpm``, ``f_hz``, ``damping_ratio``, ``dominant`` (component with the largest energy share),
    ``share``, ``moving`` (largest kinetic share), ``spring`` (largest strain share).
    """

    speeds = np.asarray(speeds_rpm, float)
    if speeds.ndim != 1 or len(speeds) < 2 or np.any(np.diff(speeds) <= 0):
        raise ParameterError("speeds_rpm", speeds_rpm, "must be at least two increasing speeds [1/min]")
    check_real("speeds_rpm[0]", float(speeds[0]), 0.0, 1e5, unit="1/min")
    n_modes = check_int("n_modes", n_modes, 1, 1000)
    F, Z, info = track_modes(lambda rpm, n: modes_at(state, rpm, n), speeds, n_modes)
    orders = excitation_orders(state.model, n_harmonics)
    return Campbell(speed_rpm=speeds, f_hz=F, damping_ratio=Z,
                    dominant=[[None if x is None else x[0] for x in row] for row in info], orders=orders,
                    crossings=find_crossings(speeds, F, Z, info, orders))


def campbell_figure(cb: Campbell, f_max_hz: float | None = None):
    """Frequencies against speed (tracked modes), the excitation orders and the crossings."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 5.6))
    top = f_max_hz or float(np.nanmax(cb.f_hz)) * 1.05
    for j in range(cb.f_hz.shape[1]):
        ax.plot(cb.speed_rpm, cb.f_hz[:, j], color="C0", lw=1.0, label="natural frequencies" if j == 0 else None)
    sp = np.array([0.0, cb.speed_rpm[-1]])
    for k, (label, o) in enumerate(cb.orders):
        gmf = "GMF" in label
        ax.plot(sp, o * sp / 60.0, color="C3" if gmf else "0.45", ls="--" if gmf else ":", lw=0.9)
        x = min(cb.speed_rpm[-1], 60.0 * top / o * 0.97)
        ax.annotate(label.split(" (")[0], (x, o * x / 60.0), fontsize=7, color="C3" if gmf else "0.35",
                    ha="right", va="bottom")
    cr = [c for c in cb.crossings if c["f_hz"] <= top]
    if cr:
        ax.plot([c["speed_rpm"] for c in cr], [c["f_hz"] for c in cr], "o", mfc="none", color="k", ms=5,
                label="crossings (critical speeds)")
    ax.set_xlim(0, cb.speed_rpm[-1])
    ax.set_ylim(0, top)
    ax.set_xlabel("drive speed [rpm]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title("Campbell diagram of the gearbox (loaded mean mesh stiffness, gyroscopic terms)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def crossing_table(cb: Campbell, f_max_hz: float | None = None) -> str:
    """The crossings as a Markdown table."""
    rows = ["| excitation | speed [rpm] | frequency [Hz] | ζ [-] | dominant (energy share) | moves | spring |",
            "|---|---:|---:|---:|---|---|---|"]
    for c in cb.crossings:
        if f_max_hz is not None and c["f_hz"] > f_max_hz:
            continue
        rows.append(f"| {c['excitation']} | {c['speed_rpm']:.0f} | {c['f_hz']:.1f} | {c['damping_ratio']:.3f} | "
                    f"{c['dominant']} ({c['share']:.2f}) | {c['moving']} | {c['spring']} |")
    return "\n".join(rows)
