"""Poincaré sections, period detection (P1/P2/P4/Pn/chaotic) and largest Lyapunov exponents.

Classes follow seed 004's cell labels: P1, P2, P4, "Pn" (any other finite period up to ``k_max``: 3, 5, 6, …),
"chaotic" (no period ≤ ``k_max`` found within the tolerance — the seed's rule, which also catches
quasi-periodic motion) and, when a Lyapunov exponent is supplied, "quasi" for non-periodic motion whose
largest exponent is not positive. "diverged" marks non-finite states.
"""

from __future__ import annotations

import math

import numpy as np

from gearbox_mbs.errors import check_int, check_real

__all__ = ["CLASSES", "CLASS_CODES", "detect_period", "classify_samples", "class_names", "class_runs",
           "largest_lyapunov_map", "joint_density", "boundary_cells", "fractions"]

#: class label → integer code stored in maps
CLASS_CODES = {"P1": 0, "P2": 1, "P4": 2, "Pn": 3, "chaotic": 4, "quasi": 5, "diverged": 6}
CLASSES = tuple(CLASS_CODES)


def detect_period(samples, tol: float = 1e-5, k_max: int = 16) -> np.ndarray:
    """Smallest K ≤ k_max with ||x_{n+K} − x_n||_∞ < tol for every n of the window, else 0.

    Parameters
    ----------
    samples : Poincaré points, shape (..., n_samples, n_state) or (..., n_samples) [-]
    tol : absolute tolerance in the units of the samples [-]
    k_max : largest period tested; needs n_samples ≥ 2 k_max [-]

    Returns
    -------
    period : int array of shape samples.shape[:-2] (or [:-1] for scalar samples); 0 = none found, −1 = non-finite
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    tol = check_real("tol", tol, 0.0, None, lo_open=True)
    k_max = check_int("k_max", k_max, 1)
    ns = x.shape[-2]
    if ns < 2 * k_max:
        raise ValueError(f"k_max = {k_max} is invalid: needs at least 2·k_max = {2 * k_max} samples, got {ns}")
    period = np.zeros(x.shape[:-2], dtype=np.int64)
    found = np.zeros(x.shape[:-2], dtype=bool)
    for K in range(1, k_max + 1):
        d = np.max(np.abs(x[..., K:, :] - x[..., :-K, :]), axis=(-1, -2))
        ok = (d < tol) & ~found
        period[ok] = K
        found |= ok
    bad = ~np.all(np.isfinite(x), axis=(-1, -2))
    period[bad] = -1
    return period


def detect_period_1d(samples, tol: float = 1e-5, k_max: int = 16) -> np.ndarray:
    """:func:`detect_period` for scalar sequences, shape (..., n_samples)."""
    return detect_period(np.asarray(samples, float)[..., None], tol, k_max)


def classify_samples(samples, tol: float = 1e-5, k_max: int = 16, lyap=None, lyap_tol: float = 1e-3):
    """Class codes (:data:`CLASS_CODES`) and periods of Poincaré sample sets.

    Parameters
    ----------
    samples : shape (n_cells, n_samples, n_state) [-]
    tol, k_max : see :func:`detect_period`
    lyap : optional largest Lyapunov exponents per period [1/period], shape (n_cells,)
    lyap_tol : exponents ≤ this count as non-chaotic ("quasi") for non-periodic cells [1/period]

    Returns
    -------
    codes : int8 array (n_cells,); periods : int array (n_cells,)
    """
    per = detect_period(samples, tol, k_max)
    codes = np.full(per.shape, CLASS_CODES["chaotic"], dtype=np.int8)
    codes[per == 1] = CLASS_CODES["P1"]
    codes[per == 2] = CLASS_CODES["P2"]
    codes[per == 4] = CLASS_CODES["P4"]
    codes[(per == 3) | (per > 4)] = CLASS_CODES["Pn"]
    if lyap is not None:
        lyap = np.asarray(lyap, float)
        codes[(per == 0) & np.isfinite(lyap) & (lyap <= lyap_tol)] = CLASS_CODES["quasi"]
    codes[per < 0] = CLASS_CODES["diverged"]
    return codes, per


def class_names(codes) -> np.ndarray:
    """Labels of integer class codes."""
    inv = np.array(CLASSES, dtype=object)
    return inv[np.asarray(codes, int)]


def class_runs(codes) -> list[tuple[int, int]]:
    """Index ranges (first, last) of the maximal runs of equal class along a 1-D sequence of codes."""
    c = np.asarray(codes).ravel()
    runs, s = [], 0
    for i in range(1, c.size + 1):
        if i == c.size or c[i] != c[s]:
            runs.append((s, i - 1))
            s = i
    return runs


def fractions(codes, classes=("P1", "P2", "P4", "Pn", "chaotic")) -> dict:
    """Fraction of cells per class (the listed classes always present; any other present class added). Sums to 1."""
    codes = np.asarray(codes).ravel()
    n = codes.size
    out = {}
    for name in CLASSES:
        cnt = int(np.count_nonzero(codes == CLASS_CODES[name]))
        if name in classes or cnt:
            out[name] = cnt / n if n else 0.0
    return out


def boundary_cells(code_map, mask=None) -> np.ndarray:
    """Boolean map of cells whose class differs from one of their 4 neighbours (seed's boundary cells).

    Parameters
    ----------
    code_map : class codes, shape (n_y, n_x)
    mask : optional boolean map of the valid cells (e.g. the computed cells of a partial map): only pairs of
        valid neighbours count, invalid cells are never boundary cells (None: all cells valid)
    """
    c = np.asarray(code_map)
    mask = None if mask is None else np.asarray(mask, dtype=bool)
    b = np.zeros(c.shape, dtype=bool)
    for a, n in (((slice(1, None), slice(None)), (slice(None, -1), slice(None))),
                 ((slice(None), slice(1, None)), (slice(None), slice(None, -1)))):
        d = c[a] != c[n]                      # neighbouring pairs along one axis
        if mask is not None:
            d &= mask[a] & mask[n]
        b[a] |= d
        b[n] |= d
    return b


def largest_lyapunov_map(step, x0, n_iter: int = 2000, n_trans: int = 200, d0: float = 1e-8, rng_seed: int = 0):
    """Largest Lyapunov exponent of a map x → step(x) by the two-trajectory (Benettin) method.

    Parameters
    ----------
    step : callable, state array → next state array (state units)
    x0 : initial state [state units]
    n_iter : iterations averaged [-]; n_trans : iterations discarded first [-]
    d0 : separation kept by renormalisation [state units]
    rng_seed : seed of the random initial offset direction [-]

    Returns
    -------
    lambda : exponent per iteration [1/iteration]
    """
    x = np.atleast_1d(np.asarray(x0, float)).copy()
    v = np.random.default_rng(rng_seed).standard_normal(x.shape)
    y = x + d0 * v / np.linalg.norm(v)
    acc = 0.0
    for k in range(n_trans + n_iter):
        x = np.atleast_1d(step(x))
        y = np.atleast_1d(step(y))
        d = float(np.linalg.norm(y - x))
        if d == 0.0:
            d = d0 * 1e-300
        if k >= n_trans:
            acc += math.log(d / d0)
        y = x + (y - x) * (d0 / d)
    return acc / n_iter


def joint_density(x, v, bins: int = 60, range_=None):
    """Joint probability density of Poincaré points (x, ẋ) (histogram normalised to unit integral).

    Parameters
    ----------
    x, v : Poincaré coordinates and velocities [unit_x], [unit_v]
    bins : histogram bins per axis [-]; range_ : ((x_lo, x_hi), (v_lo, v_hi)) or None [unit_x], [unit_v]

    Returns
    -------
    density : (bins, bins) [1/(unit_x·unit_v)]; x_edges [unit_x], v_edges [unit_v]
    """
    H, xe, ve = np.histogram2d(np.ravel(x), np.ravel(v), bins=bins, range=range_, density=True)
    return H, xe, ve
