"""Per-run metrics of a results file: the numbers a sweep tabulates, read from the contract channels
(docs/architecture.md) in the steady-state window. Lines are read by one least-squares fit of every gear line
(:func:`gearbox_mbs.post.signal.fit_gear_lines`), so neighbouring lines do not leak into each other."""

from __future__ import annotations

import math

import numpy as np

from gearbox_mbs.errors import ParameterError, check_real
from gearbox_mbs.post import signal as sig
from gearbox_mbs.post.results import Results

#: metric names of :func:`run_metrics` (units in the names)
METRICS = ("mesh_frequency_hz", "mesh_force_amp_L_n", "mesh_force_amp_R_n", "housing_acc_amp_ms2", "dte_pp_m",
           "bearing_force_max_n")


def steady_mask(res: Results, t_steady_s: float | None = None) -> np.ndarray:
    """Samples of the steady-state window from ``t_steady_s`` [s] (default the results' ``steady_start``):
    its longest stretch on a uniform time step (a solver's step of another length — e.g. the short last step
    to t_end after an adaptive step — splits the record; spectral lines need one uniform grid)."""
    t0 = res.info.steady_start_s if t_steady_s is None else t_steady_s
    mask = res.window(t0)
    idx = np.nonzero(mask)[0]
    if idx.size < 3:
        return mask
    d = np.diff(res.time[idx])
    dt = float(np.median(d))
    cuts = np.nonzero(np.abs(d - dt) > 1e-6 * dt)[0]            # sample idx[c] | idx[c + 1] are not dt apart
    if cuts.size:
        starts = np.r_[0, cuts + 1]
        ends = np.r_[cuts, idx.size - 1]                          # inclusive
        k = int(np.argmax(ends - starts))
        mask = np.zeros_like(mask)
        mask[idx[starts[k]]:idx[ends[k]] + 1] = True
    return mask


def _shaft_frequencies(res: Results) -> dict:
    info = res.info
    return {n: f for n in info.shaft_speed_ratios if (f := info.shaft_frequency_hz(n))}


def _gmf_line(t, x, mesh_frequency_hz: float, shafts: dict) -> float:
    """1×GMF amplitude of ``x(t)``, fitted with GMF harmonics 1–4 and the shaft lines ``shafts`` [Hz]."""
    fit = sig.fit_gear_lines(t, np.asarray(x, float), mesh_frequency_hz, shafts or None,
                             n_harmonics=4, n_sidebands=1 if shafts else 0, n_shaft_harmonics=1)
    return fit.amplitude_of("1xGMF")


def run_metrics(res: Results, *, mesh_frequency_hz: float | None = None, t_steady_s: float | None = None,
                pair: str | None = None, sensor: str | None = None) -> dict:
    """The sweep metrics of one run.

    Parameters
    ----------
    res : the run's results (channels ``mesh_force.<pair>.<L|R>`` [N], ``dte.<pair>.<L|R>`` [m],
        ``bearing_force.<bearing>.<x|y|z>`` [N], ``housing_acc.<sensor>.<x|y|z>`` [m/s²])
    mesh_frequency_hz : [Hz]; default the results' ``mesh_frequency_hz``
    t_steady_s : start of the analysed window [s]; default the results' ``steady_start``
    pair : mesh (default the first in sorted order); sensor : housing sensor (default: all of them)

    Returns
    -------
    dict: ``mesh_frequency_hz`` [Hz]; ``mesh_force_amp_L_n``, ``mesh_force_amp_R_n`` — amplitude of each half's
    normal mesh force at 1×GMF [N]; ``housing_acc_amp_ms2`` — largest over the sensors of the vector amplitude
    sqrt(Ax² + Ay² + Az²) at 1×GMF [m/s²]; ``dte_pp_m`` — largest peak-to-peak DTE over the halves [m];
    ``bearing_force_max_n`` — largest |F| of any bearing in the window [N]. A metric whose channels the run
    lacks (housing accelerations of a rigid housing) is None.
    """
    info = res.info
    f_m = mesh_frequency_hz if mesh_frequency_hz is not None else info.mesh_frequency_hz
    if f_m is None:
        raise ParameterError("mesh_frequency_hz", None, "not in the results metadata: give it (> 0 Hz)")
    f_m = check_real("mesh_frequency_hz", f_m, 0.0, lo_open=True, unit="Hz")
    t0 = info.steady_start_s if t_steady_s is None else check_real("t_steady_s", t_steady_s, unit="s")
    win = steady_mask(res, t0)
    if win.sum() < 8 or (res.time[win][-1] - res.time[win][0]) * f_m < 4:
        raise ParameterError("t_steady_s", t0, "the steady-state window from there holds fewer than 4 mesh periods")
    names = list(res.channels)
    pairs = sorted({k.split(".")[1] for k in names if k.startswith("mesh_force.") and k.count(".") >= 2})
    pair = pair or (pairs[0] if pairs else None)

    shafts, tw = _shaft_frequencies(res), res.time[win]

    def amp(name):
        return _gmf_line(tw, res[name][win], f_m, shafts)

    out = {"mesh_frequency_hz": f_m}
    for half in "LR":
        k = f"mesh_force.{pair}.{half}"
        out[f"mesh_force_amp_{half}_n"] = amp(k) if k in res.channels else None
    acc = {}
    for k in names:
        if k.startswith("housing_acc."):
            s = k[len("housing_acc."):].rsplit(".", 1)[0]
            if sensor in (None, s):
                acc[s] = acc.get(s, 0.0) + amp(k) ** 2
    out["housing_acc_amp_ms2"] = math.sqrt(max(acc.values())) if acc else None
    dte = [float(np.ptp(res[k][win])) for k in names if k.startswith(f"dte.{pair}.")]
    out["dte_pp_m"] = max(dte) if dte else None
    mags = {}
    for k in names:
        if k.startswith("bearing_force."):
            b = k.rsplit(".", 1)[0]
            mags[b] = mags.get(b, 0.0) + np.asarray(res[k][win], float) ** 2
    out["bearing_force_max_n"] = float(max(np.sqrt(v).max() for v in mags.values())) if mags else None
    return out
