"""Cell mapping of the star train: parameter-plane solution domains and state-space basins, with checkpoints.

Every cell of a regular ``grid × grid`` discretisation is mapped forward (Poincaré map at the mesh period,
θ = 0) by the RK4 engine for ``n_periods`` forcing periods; its last ``n_keep`` Poincaré points are classified
(:mod:`gearbox_mbs.reduced.dynamics_classify`). Planes (seed 004):

- ``state``: initial (u1, u1') ∈ [−1, 1]² of the first sun–planet mesh coordinate, all other coordinates 0,
  at a fixed operating point → basins of attraction;
- ``speed-power``, ``speed-damping``, ``power-damping``: zero initial state, two parameters on the axes →
  parameter solution domains.

Cells are processed in chunks; after each chunk the partial map is saved atomically to the checkpoint file
(if given) and a later call with the same specification resumes from it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from gearbox_mbs.errors import check_choice, check_int, check_real, ParameterError
from gearbox_mbs.io import load_npz, save_npz_atomic
from gearbox_mbs.reduced import rk4_kernels as rk
from gearbox_mbs.reduced.dynamics_classify import boundary_cells, CLASS_CODES, classify_samples, fractions
from gearbox_mbs.reduced.planetary import build_model, OperatingPoint, StarTrainParameters
from gearbox_mbs.reduced.random_excitation import draw_cells, RandomSpec

__all__ = ["MapSpec", "MapResult", "compute_map", "PLANES"]

PLANES = ("state", "speed-power", "speed-damping", "power-damping")
_DEFAULT_RANGES = {"speed": (4000.0, 20000.0), "power": (1.5e6, 4.0e6), "damping": (0.05, 0.20),
                   "x": (-1.0, 1.0), "v": (-1.0, 1.0)}


@dataclass(frozen=True)
class MapSpec:
    """What to map.

    Parameters
    ----------
    plane : one of :data:`PLANES`
    grid : cells per axis [-]
    speed_rpm : operating speed where speed is not an axis [r/min]
    power : operating power where power is not an axis [W]
    zeta : damping ratio where damping is not an axis [-] (None: the parameter set's)
    x_range, y_range : axis ranges (None: seed's: speed 4000–20000 r/min, power 1.5–4 MW [W], damping
        0.05–0.20, state ±1) in the axis unit ([r/min], [W], [-], [-])
    n_periods : forcing periods per cell [-]; n_steps : RK4 steps per period [-]
    n_keep : Poincaré points kept per cell [-]; k_max : largest period detected [-]
    tol : period tolerance on the dimensionless state [-]
    lyapunov : also compute the largest Lyapunov exponent per cell (splits non-periodic into chaotic/quasi)
    lyap_tol : exponent threshold for "chaotic" [1/period]
    """

    plane: str = "state"
    grid: int = 200
    speed_rpm: float = 9000.0
    power: float = 3.0e6
    zeta: float | None = None
    x_range: tuple | None = None
    y_range: tuple | None = None
    n_periods: int = 300
    n_steps: int = 64
    n_keep: int = 32
    k_max: int = 16
    tol: float = 1e-5
    lyapunov: bool = False
    lyap_tol: float = 1e-2

    def __post_init__(self):
        check_choice("plane", self.plane, PLANES)
        check_int("grid", self.grid, 1, 4000)
        OperatingPoint(self.speed_rpm, self.power)
        if self.zeta is not None:
            check_real("zeta", self.zeta, 0.0, 2.0)
        check_int("n_periods", self.n_periods, 2)
        check_int("n_steps", self.n_steps, 4)
        check_int("k_max", self.k_max, 1)
        check_int("n_keep", self.n_keep, 2 * self.k_max, self.n_periods)
        check_real("tol", self.tol, 0.0, None, lo_open=True)
        for name in ("x_range", "y_range"):
            r = getattr(self, name)
            if r is not None and (len(r) != 2 or not float(r[0]) < float(r[1])):
                raise ParameterError(name, r, "must be (low, high) with low < high")

    @property
    def axes(self) -> tuple[str, str]:
        return {"state": ("x", "v"), "speed-power": ("speed", "power"), "speed-damping": ("speed", "damping"),
                "power-damping": ("power", "damping")}[self.plane]

    def axis_values(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre values of the x and y axes (axis units: r/min, W, -, -)."""
        ax, ay = self.axes
        rx = self.x_range or _DEFAULT_RANGES[ax]
        ry = self.y_range or _DEFAULT_RANGES[ay]
        g = self.grid
        c = (np.arange(g) + 0.5) / g
        return rx[0] + c * (rx[1] - rx[0]), ry[0] + c * (ry[1] - ry[0])

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}


@dataclass
class MapResult:
    """A classified map.

    Attributes
    ----------
    spec : the :class:`MapSpec`
    x, y : axis cell-centre values (axis units)
    codes : class codes, shape (grid_y, grid_x) (rows = y axis); −1 = not computed (partial map)
    periods : detected period per cell (0 none, −1 diverged)
    last_point : last Poincaré point (u1, u1') per cell [-], shape (grid_y, grid_x, 2)
    lyap : largest Lyapunov exponent per cell [1/period] (NaN unless computed)
    wall_s : wall time of this call [s]; resumed : cells taken from a checkpoint [-]
    """

    spec: MapSpec
    x: np.ndarray
    y: np.ndarray
    codes: np.ndarray
    periods: np.ndarray
    last_point: np.ndarray
    lyap: np.ndarray
    wall_s: float
    resumed: int = 0
    meta: dict = field(default_factory=dict)

    @property
    def computed(self) -> np.ndarray:
        """Boolean map of the classified cells (a map stopped by ``max_chunks`` holds code −1 elsewhere)."""
        return self.codes >= 0

    @property
    def missing_cells(self) -> int:
        """Number of cells not computed (0 for a complete map) [-]."""
        return int(self.codes.size - np.count_nonzero(self.computed))

    @property
    def fractions(self) -> dict:
        """Class fractions over the computed cells only (sum 1 unless no cell is computed)."""
        return fractions(self.codes[self.computed])

    @property
    def boundary(self) -> np.ndarray:
        """Computed cells whose class differs from one of their computed 4 neighbours (missing cells: False)."""
        return boundary_cells(self.codes, mask=self.computed)

    def summary(self) -> dict:
        ok = self.computed
        return {"plane": self.spec.plane, "grid": self.spec.grid, "fractions": self.fractions,
                "boundary_fraction": float(self.boundary[ok].mean()) if ok.any() else 0.0,
                "missing_cells": self.missing_cells, "wall_s": self.wall_s,
                "n_periods": self.spec.n_periods, "n_steps": self.spec.n_steps, "resumed_cells": self.resumed}


def _omega_torque(model, speed_rpm, power):
    """Dimensionless mesh frequency ω/ω_n [-] and sun torque [N m] at sun speed [r/min] and power [W].

    Array twin of :meth:`ReducedStarModel.omega_hat` and :attr:`OperatingPoint.torque_sun` (those take one
    validated operating point); the operation order is that of the maps, so map results stay bit for bit.
    """
    zp = model.params.z_sun * 2.0 * math.pi / 60.0 / model.omega_n   # ω per r/min
    return speed_rpm * zp, power / (speed_rpm * 2.0 * math.pi / 60.0)


def cell_batch(model, params: StarTrainParameters, spec: MapSpec, idx: np.ndarray, random=None) -> rk.CellBatch:
    """Per-cell inputs of the flat cell indices ``idx`` (row-major over (y, x)).

    Parameters
    ----------
    model, params : reduced model and its parameter set
    spec : map specification
    idx : flat cell indices [-]
    random : optional :class:`~gearbox_mbs.reduced.random_excitation.RandomSpec` (one draw per mesh cycle)
    """
    g = spec.grid
    xs, ys = spec.axis_values()
    ix, iy = idx % g, idx // g
    ax, ay = spec.axes
    n = idx.size
    nq = model.n_q
    y0 = np.zeros((n, 2 * nq))
    speed = np.full(n, spec.speed_rpm)
    power = np.full(n, spec.power)
    zeta = np.full(n, params.zeta if spec.zeta is None else spec.zeta)
    vals = {ax: xs[ix], ay: ys[iy]}
    if spec.plane == "state":
        y0[:, 0] = vals["x"]
        y0[:, nq] = vals["v"]
    speed = vals.get("speed", speed)
    power = vals.get("power", power)
    zeta = vals.get("damping", zeta)
    b = np.full(n, model.b_hat)
    omega, torque = _omega_torque(model, speed, power)
    if random is not None:
        draws = draw_cells(random, idx, spec.n_periods)                 # (n, n_periods) in the parameter's unit
        if random.parameter == "zeta":
            zeta = draws
        elif random.parameter == "power":
            torque = draws / (speed * 2.0 * math.pi / 60.0)[:, None]
        elif random.parameter == "speed":
            omega, torque = _omega_torque(model, draws, power[:, None])
        elif random.parameter == "backlash":
            b = draws
    return rk.make_batch(y0, omega, torque, zeta, b, params.eps, params.te_amplitude / params.length_scale)


def _check_random(spec: MapSpec, random) -> None:
    """A random parameter replaces the cell's value of that parameter every mesh cycle: it must not also be a
    plane axis, and random damping leaves no use for a fixed ``spec.zeta`` (both would be silently ignored)."""
    axis = {"zeta": "damping", "speed": "speed", "power": "power"}.get(random.parameter)
    if axis in spec.axes:
        raise ParameterError("random", random.parameter, f"is an axis of the {spec.plane!r} plane (the per-cycle "
                             "draws would replace the axis values); use another plane")
    if random.parameter == "zeta" and spec.zeta is not None:
        raise ParameterError("zeta", spec.zeta, f"cannot be combined with random damping (zeta drawn every mesh "
                             f"cycle from N({random.mean:g}, {random.std:g}^2)); leave zeta unset")


def _key(params, spec, random) -> str:
    d = {"params": dataclasses.asdict(params), "spec": spec.to_dict(),
         "random": None if random is None else dataclasses.asdict(random)}
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


def compute_map(params: StarTrainParameters, spec: MapSpec, *, checkpoint: str | os.PathLike | None = None,
                chunk_cells: int = 2000, backend: str = "numba", quiet: bool = False, random=None,
                max_chunks: int | None = None) -> MapResult:
    """Classify every cell of ``spec`` (resuming from ``checkpoint`` if it holds the same specification).

    Parameters
    ----------
    params : star train parameters
    spec : map specification
    checkpoint : npz file updated after every chunk (None: no checkpoint)
    chunk_cells : cells integrated per kernel call [-]
    backend : "numba" or "numpy"
    quiet : no progress bar
    random : optional random excitation (:class:`~gearbox_mbs.reduced.random_excitation.RandomSpec`); its
        parameter must not be a plane axis, and random damping excludes ``spec.zeta``
    max_chunks : stop after this many chunks (simulates an interruption; the map is then partial) [-]
    """
    t0 = time.perf_counter()
    chunk_cells = check_int("chunk_cells", chunk_cells, 1)
    if random is not None:
        _check_random(spec, random)
    model = build_model(params)
    tables = rk.make_tables(model, spec.n_steps)
    g = spec.grid
    nc = g * g
    key = _key(params, spec, random)
    codes = np.full(nc, -1, dtype=np.int8)
    periods = np.zeros(nc, dtype=np.int64)
    last = np.full((nc, 2), np.nan)
    lyap = np.full(nc, np.nan)
    done = np.zeros(nc, dtype=bool)
    if checkpoint is not None and os.path.exists(checkpoint):
        arr, meta = load_npz(checkpoint)
        if meta.get("key") != key:
            raise ValueError(f"checkpoint = {str(checkpoint)!r} is invalid: it belongs to another map "
                             f"(key {meta.get('key')} != {key}); delete it or choose another file")
        codes, periods, last, lyap, done = arr["codes"], arr["periods"], arr["last_point"], arr["lyap"], arr["done"]
    resumed = int(done.sum())
    starts = [s for s in range(0, nc, chunk_cells) if not done[s:s + chunk_cells].all()]
    bar = None
    if not quiet:
        from tqdm.auto import tqdm
        bar = tqdm(total=nc, initial=resumed, desc=f"cell map {spec.plane} {g}x{g}", unit="cell")
    d0 = 1e-7 if spec.lyapunov else 0.0
    for ic, s in enumerate(starts):
        if max_chunks is not None and ic >= max_chunks:
            break
        idx = np.arange(s, min(s + chunk_cells, nc))
        batch = cell_batch(model, params, spec, idx, random)
        out, ly = rk.integrate_cells(model, tables, batch, spec.n_periods, spec.n_keep, backend=backend,
                                     lyapunov_d0=d0, n_trans_lyap=spec.n_periods // 2)
        c, p = classify_samples(out, spec.tol, spec.k_max, lyap=ly if spec.lyapunov else None,
                                lyap_tol=spec.lyap_tol)
        codes[idx], periods[idx], lyap[idx] = c, p, ly
        last[idx] = out[:, -1, [0, model.n_q]]
        done[idx] = True
        if checkpoint is not None:
            save_npz_atomic(checkpoint, {"codes": codes, "periods": periods, "last_point": last, "lyap": lyap,
                                         "done": done}, {"key": key, "spec": spec.to_dict()})
        if bar is not None:
            bar.update(idx.size)
    if bar is not None:
        bar.close()
    xs, ys = spec.axis_values()
    res = MapResult(spec=spec, x=xs, y=ys, codes=codes.reshape(g, g), periods=periods.reshape(g, g),
                    last_point=last.reshape(g, g, 2), lyap=lyap.reshape(g, g),
                    wall_s=time.perf_counter() - t0, resumed=resumed,
                    meta={"key": key, "complete": bool(done.all()), "backend": backend})
    return res


def plot_map(res: MapResult, ax=None, title: str | None = None):
    """Class map with a legend of the classes and their fractions (of the computed cells). Returns the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch
    colours = ["#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#d62728", "#8c564b", "#7f7f7f"]
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 5))
    else:
        fig = ax.figure
    cm = ListedColormap(colours)
    cm.set_under("white")   # code −1: not computed (else drawn in the lowest class colour, as P1)
    ext = [res.x[0], res.x[-1], res.y[0], res.y[-1]]
    ax.imshow(res.codes, origin="lower", cmap=cm, vmin=-0.5, vmax=len(colours) - 0.5, extent=ext,
              aspect="auto", interpolation="nearest")
    fr = res.fractions
    handles = [Patch(color=colours[CLASS_CODES[k]], label=f"{k} {100 * v:.1f} %") for k, v in fr.items() if v > 0]
    if res.missing_cells:
        handles.append(Patch(facecolor="white", edgecolor="k", label=f"not computed: {res.missing_cells} cells"))
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    lab = {"x": "u1 [-]", "v": "u1' [-]", "speed": "speed [r/min]", "power": "power [W]", "damping": "zeta [-]"}
    ax.set_xlabel(lab[res.spec.axes[0]])
    ax.set_ylabel(lab[res.spec.axes[1]])
    ax.set_title(title or f"{res.spec.plane} map ({res.spec.grid}²)")
    return fig


# ---------------------------------------------------------------------------------------------- 1-D
BIFURCATION_PARAMETERS = ("speed", "power", "damping", "eps", "backlash")


@dataclass
class BifurcationResult:
    """Poincaré points against one parameter.

    Attributes
    ----------
    parameter : swept name; values : its values (r/min, W, -, -, - for b0/L)
    points : Poincaré points (u1, u1') of the last n_keep periods [-], shape (n, n_keep, 2)
    codes, periods : classes and periods per value; lyap : largest Lyapunov exponent [1/period]
    wall_s : wall time [s]
    """

    parameter: str
    values: np.ndarray
    points: np.ndarray
    codes: np.ndarray
    periods: np.ndarray
    lyap: np.ndarray
    wall_s: float

    def summary(self) -> dict:
        return {"parameter": self.parameter, "n": int(self.values.size), "fractions": fractions(self.codes),
                "lyap_max": float(np.nanmax(self.lyap)) if np.isfinite(self.lyap).any() else None,
                "wall_s": self.wall_s}


#: values integrated per kernel call when :func:`bifurcation` shows a progress bar (a multiple of the SIMD block of 8)
BIFURCATION_CHUNK = 64


def bifurcation(params: StarTrainParameters, parameter: str, values, *, speed_rpm: float = 9000.0,
                power: float = 3.0e6, n_periods: int = 400, n_steps: int = 64, n_keep: int = 64, k_max: int = 16,
                tol: float = 1e-5, lyapunov: bool = True, lyap_tol: float = 1e-2, y0=None,
                backend: str = "numba", quiet: bool = True) -> BifurcationResult:
    """Bifurcation diagram: integrate every parameter value from ``y0`` (default 0) and keep Poincaré points.

    Parameters
    ----------
    params : parameter set (ζ, ε, b, E defaults)
    parameter : one of :data:`BIFURCATION_PARAMETERS`
    values : parameter values (speed [r/min], power [W], damping [-], eps [-], backlash b0/L [-])
    speed_rpm, power : fixed operating point for the other parameters [r/min], [W]
    n_periods, n_steps, n_keep, k_max, tol : integration and period-detection settings [-]
    lyapunov : compute the largest Lyapunov exponent (chaos = exponent > lyap_tol [1/period])
    y0 : initial state [-], shape (2(N+1),)
    backend : "numba" or "numpy"
    quiet : no progress bar (default); with False a tqdm bar counts the values, integrated in chunks of
        :data:`BIFURCATION_CHUNK` (each value is integrated on its own: the result does not depend on the chunks)
    """
    check_choice("parameter", parameter, BIFURCATION_PARAMETERS)
    t0 = time.perf_counter()
    vals = np.asarray(values, dtype=float).ravel()
    if vals.size == 0:
        raise ParameterError("values", "[]", "must hold at least one value")
    # the valid ranges are intervals: checking the extreme values (NaN anywhere makes them NaN) suffices
    for v in (float(np.min(vals)), float(np.max(vals))):
        OperatingPoint(v if parameter == "speed" else speed_rpm, v if parameter == "power" else power)
        if parameter in ("damping", "eps"):
            params.with_(**{"zeta" if parameter == "damping" else "eps": v})
        elif parameter == "backlash":  # the parameter set's range of b0 [m], in units of L
            check_real("backlash", v, 0.0, 1e-2 / params.length_scale, unit="(b0/L, dimensionless)")
    model = build_model(params)
    tables = rk.make_tables(model, n_steps)
    n = vals.size
    speed = np.full(n, float(speed_rpm))
    pw = np.full(n, float(power))
    zeta = np.full(n, params.zeta)
    eps = np.full(n, params.eps)
    b = np.full(n, model.b_hat)
    {"speed": speed, "power": pw, "damping": zeta, "eps": eps, "backlash": b}[parameter][:] = vals
    omega, torque = _omega_torque(model, speed, pw)
    Y0 = np.zeros((n, 2 * model.n_q)) if y0 is None else np.tile(np.asarray(y0, float), (n, 1))
    te = params.te_amplitude / params.length_scale
    bar = None
    if not quiet:
        from tqdm.auto import tqdm
        bar = tqdm(total=n, desc=f"bifurcation {parameter}", unit="value")
    parts = []
    for s in range(0, n, BIFURCATION_CHUNK if bar is not None else n):
        i = slice(s, min(s + BIFURCATION_CHUNK if bar is not None else n, n))
        batch = rk.make_batch(Y0[i], omega[i], torque[i], zeta[i], b[i], eps[i], te)
        parts.append(rk.integrate_cells(model, tables, batch, n_periods, n_keep, backend=backend,
                                        lyapunov_d0=1e-7 if lyapunov else 0.0, n_trans_lyap=n_periods // 2))
        if bar is not None:
            bar.update(i.stop - i.start)
    if bar is not None:
        bar.close()
    out = np.concatenate([p[0] for p in parts])
    ly = np.concatenate([p[1] for p in parts])
    codes, per = classify_samples(out, tol, k_max, lyap=ly if lyapunov else None, lyap_tol=lyap_tol)
    return BifurcationResult(parameter=parameter, values=vals, points=out[:, :, [0, model.n_q]], codes=codes,
                             periods=per, lyap=ly, wall_s=time.perf_counter() - t0)


def plot_bifurcation(res: BifurcationResult, ax=None):
    """Poincaré points u1 against the parameter, with the Lyapunov exponent below. Returns the figure."""
    import matplotlib.pyplot as plt
    if ax is None:
        fig, (ax, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6), gridspec_kw={"height_ratios": [3, 1]})
    else:
        fig, ax2 = ax.figure, None
    v = np.repeat(res.values, res.points.shape[1])
    ax.plot(v, res.points[:, :, 0].ravel(), ",k", alpha=0.6)
    ax.set_ylabel("Poincaré u1 [-]")
    if ax2 is not None:
        ax2.plot(res.values, res.lyap, "-r", lw=0.8)
        ax2.axhline(0.0, color="k", lw=0.5)
        ax2.set_ylabel("λ₁ [1/period]")
        ax2.set_xlabel(res.parameter)
    return fig


def random_basin_fractions(params, map_spec, random_spec: RandomSpec, n_realisations: int = 3, *,
                           quiet: bool = True, backend: str = "numba") -> dict:
    """Basin fractions over independent realisations with 95 % confidence half-widths.

    The half-width is 1.96 s / sqrt(R) over R realisations (s: sample standard deviation); with R = 1 it is
    the binomial 1.96 sqrt(p(1−p)/n_cells), a lower bound because neighbouring cells are correlated.

    Parameters
    ----------
    params : star train parameters; map_spec : map specification (usually the state plane)
    random_spec : random parameter (its seed is offset by the realisation number)
    n_realisations : R [-]
    """
    R = check_int("n_realisations", n_realisations, 1, 1000)
    fr = []
    for r in range(R):
        res = compute_map(params, map_spec, random=dataclasses.replace(random_spec, seed=random_spec.seed + r),
                          quiet=quiet, backend=backend)
        fr.append(res.fractions)
    keys = sorted({k for f in fr for k in f})
    mat = np.array([[f.get(k, 0.0) for k in keys] for f in fr])
    mean = mat.mean(axis=0)
    if R > 1:
        half = 1.96 * mat.std(axis=0, ddof=1) / math.sqrt(R)
    else:
        half = 1.96 * np.sqrt(mean * (1 - mean) / (map_spec.grid ** 2))
    return {"classes": keys, "mean": dict(zip(keys, mean)), "ci95": dict(zip(keys, half)),
            "realisations": [dict(zip(keys, row)) for row in mat], "seed": random_spec.seed, "R": R}
