"""Sweep report: the summary and distribution tables and the plots of a sweep's records."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gearbox_mbs.io import save_csv_atomic, save_figure_atomic
from gearbox_mbs.workflows.sweep_spec import Case, load_records, Sweep





# ------------------------------------------------------------------------------------------------ summary
def summary_rows(sweep: Sweep, cases: list[Case] | None = None, records: dict | None = None,
                 out_dir=None) -> list[dict]:
    """One row per case (sweep order): ``case_id, status, <varied>..., <metrics>..., error``.

    Cases without a record yet have status ``pending``. Wall times are left out so that the table of a
    deterministic runner is the same whatever the executor, worker count or interruptions.
    """
    cases = sweep.cases() if cases is None else cases
    records = load_records(out_dir) if records is None else records
    rows = []
    for c in cases:
        r = records.get(c.id)
        row = {"case_id": c.id, "status": r["status"] if r else "pending"}
        if sweep.n_random:
            row["draw"] = c.draw
        row.update(c.varied)
        if r:
            row.update(r.get("metrics", {}))
            row["error"] = r.get("error", "").splitlines()[0] if r.get("error") else ""
        else:
            row["error"] = ""
        rows.append(row)
    return rows


def _fieldnames(sweep: Sweep, rows: list[dict]) -> list[str]:
    head = ["case_id", "status", *(["draw"] if sweep.n_random else []), *sweep.varied_names]
    metrics = []
    for r in rows:
        metrics += [k for k in r if k not in head and k != "error" and k not in metrics]
    return [*head, *metrics, "error"]


def write_summary(sweep: Sweep, out_dir, cases=None, records=None) -> Path:
    """Write ``OUT/summary.csv`` (see :func:`summary_rows`) atomically; return its path."""
    rows = summary_rows(sweep, cases, records, out_dir)
    rows = [{k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows]
    return save_csv_atomic(Path(out_dir) / "summary.csv", rows, _fieldnames(sweep, rows))


def distribution_rows(sweep: Sweep, rows: list[dict], metrics: list[str] | None = None) -> list[dict]:
    """Statistics of each metric over the ok cases, per grid/list group (the random-sweep result table).

    Returns rows ``group, metric, n, mean, std, min, p05, p50, p95, max`` (quantiles with linear
    interpolation; ``std`` with ddof = 1); non-finite values are left out of ``n`` and the statistics.
    """
    ok = [r for r in rows if r["status"] == "ok"]
    out = []
    for label, rs in _groups(sweep, ok).items():
        for m in (_numeric_metrics(sweep, rows) if metrics is None else metrics):
            v = np.array([r[m] for r in rs if isinstance(r.get(m), (int, float))], float)
            v = v[np.isfinite(v)]
            st = {"group": label, "metric": m, "n": int(v.size)}
            if v.size:
                q = np.quantile(v, [0.05, 0.5, 0.95])
                st.update(mean=float(v.mean()), std=float(v.std(ddof=1)) if v.size > 1 else float("nan"),
                          min=float(v.min()), p05=float(q[0]), p50=float(q[1]), p95=float(q[2]),
                          max=float(v.max()))
            out.append(st)
    return out


def _numeric_metrics(sweep: Sweep, rows):
    names = list(sweep.varied_names)
    for r in rows:
        if r["status"] != "ok":
            continue
        for k, v in r.items():
            if k in ("case_id", "status", "draw", "error") or k in names:
                continue
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                names.append(k)
    return names[len(sweep.varied_names):]


def plot_metric_vs_parameters(sweep: Sweep, rows: list[dict], metric: str):
    """Figure: ``metric`` of the ok cases against each varied numeric parameter (one panel each)."""
    from matplotlib.figure import Figure
    params = [p for p in sweep.varied_names if all(isinstance(r[p], (int, float)) for r in rows)]
    fig = Figure(figsize=(4.2 * max(len(params), 1), 3.4), layout="constrained")
    axes = fig.subplots(1, max(len(params), 1), squeeze=False)[0]
    ok = [r for r in rows if r["status"] == "ok" and isinstance(r.get(metric), (int, float))]
    for ax, p in zip(axes, params):
        groups = _groups(sweep, ok, exclude=p)
        for label, rs in groups.items():
            rs = sorted(rs, key=lambda r: r[p])
            x, y = [r[p] for r in rs], [r[metric] for r in rs]
            style = "o-" if not sweep.n_random else "o"
            ax.plot(x, y, style, ms=3 if sweep.n_random else 5, label=label or None,
                    alpha=0.6 if sweep.n_random else 1.0)
        ax.set_xlabel(p)
        ax.set_ylabel(metric)
        ax.grid(True, alpha=0.3)
        if len(groups) > 1:
            ax.legend(fontsize=7)
    fig.suptitle(f"{sweep.name}: {metric}")
    return fig


def _groups(sweep: Sweep, rows, exclude=None) -> dict[str, list]:
    """Rows grouped by the values of the non-random varied parameters other than ``exclude``."""
    keys = [k for k in (*sweep.grid, *sweep.lists) if k != exclude]
    if sweep.n_random == 0 and exclude is not None:
        keys = []  # a grid: plot everything against each parameter
    out: dict[str, list] = {}
    for r in rows:
        out.setdefault(", ".join(f"{k}={r[k]:g}" if isinstance(r[k], (int, float)) else f"{k}={r[k]}"
                                 for k in keys), []).append(r)
    return out


def plot_distribution(sweep: Sweep, rows: list[dict], metric: str):
    """Figure: histogram and empirical CDF of ``metric`` over the ok cases, one curve per grid/list group."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(9, 3.4), layout="constrained")
    ax_h, ax_c = fig.subplots(1, 2)
    ok = [r for r in rows if r["status"] == "ok" and isinstance(r.get(metric), (int, float))
          and math.isfinite(r[metric])]
    groups = _groups(sweep, ok)
    allv = [r[metric] for r in ok]
    bins = np.histogram_bin_edges(allv, bins=max(5, int(np.sqrt(len(allv) / max(len(groups), 1))))) \
        if allv else 10
    for label, rs in groups.items():
        v = np.sort([r[metric] for r in rs])
        ax_h.hist(v, bins=bins, alpha=0.5, label=label or None)
        ax_c.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=label or None)
    ax_h.set_xlabel(metric)
    ax_h.set_ylabel("cases")
    ax_c.set_xlabel(metric)
    ax_c.set_ylabel("empirical CDF")
    for ax in (ax_h, ax_c):
        ax.grid(True, alpha=0.3)
        ax.tick_params(axis="x", labelrotation=30)
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=7)
    fig.suptitle(f"{sweep.name}: distribution of {metric} ({len(ok)} cases)")
    return fig


def write_plot_files(sweep: Sweep, out_dir, rows: list[dict], metrics: list[str] | None = None) -> list[Path]:
    """Save metric-vs-parameter plots (and distributions for random sweeps) to ``OUT/plots/``.

    ``metrics`` restricts the plotted metrics (default: every numeric metric of the ok cases).
    """
    plots = Path(out_dir) / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    paths = []
    for m in (_numeric_metrics(sweep, rows) if metrics is None else metrics):
        figs = [("vs", plot_metric_vs_parameters(sweep, rows, m))]
        if sweep.n_random:
            figs.append(("dist", plot_distribution(sweep, rows, m)))
        for kind, fig in figs:
            paths.append(save_figure_atomic(fig, plots / f"{m}_{kind}.png", dpi=110))
    return paths
