"""``gearbox-mbs validate``: run the validation cases and write ``report.md`` and ``report.json``.

Every case compares our value(s) with an independent reference (a published number, a closed form or a
second method; see :mod:`gearbox_mbs.workflows.validation`). Exit code 0 if every case is within its band,
1 if any case is out of band or failed to compute (the report is written all the same), 2 on bad input.
"""

from __future__ import annotations

import platform
import shlex
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from gearbox_mbs.cli import emit_json
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.workflows.validation import CASES, CaseResult, run_case, select_cases

DEFAULT_OUT = "out/validation"


def add_arguments(p) -> None:
    p.add_argument("--cases", default=None, metavar="NAME,NAME",
                   help="comma-separated case names, full-only ones included (default: the default set, "
                        "with --full all; --list shows them)")
    p.add_argument("--list", action="store_true", help="list the cases (default and --full) and exit")
    p.add_argument("--full", action="store_true",
                   help="add the slower cases (Exudyn gearbox, housing FE) to the default set")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR",
                   help=f"folder for report.md and report.json (default {DEFAULT_OUT})")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")


# ------------------------------------------------------------------------------------------- report
def _fmt(v: float | None, spec: str = ".6g") -> str:
    return "nan" if v is None else format(v, spec)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _deviation_text(c: dict) -> str:
    if c["deviation"] is None:
        return "–" if c["status"] == "error" else "nan"
    if c["band_kind"] == "rel":
        return f"{c['deviation']:.3g} rel."
    return f"{c['deviation']:.3g}" + ("" if c["unit"] == "-" else f" {c['unit']}")


def _values(values, shown: int = 5) -> str:
    """Up to ``shown`` values joined by ' / ' (the details section lists all)."""
    if not values:
        return "–"
    text = " / ".join(_fmt(v) for v in values[:shown])
    return text if len(values) <= shown else f"{text} / … ({len(values)} values in the details)"


def report_dict(results: list[CaseResult], meta: dict) -> dict:
    """The JSON report: ``meta`` (date, versions, command, timing), counts and one entry per case."""
    n_pass = sum(r.status == "pass" for r in results)
    n_fail = sum(r.status == "fail" for r in results)
    n_err = sum(r.status == "error" for r in results)
    return {"command": "validate", **meta, "n_cases": len(results), "n_pass": n_pass, "n_fail": n_fail,
            "n_error": n_err, "all_pass": n_pass == len(results), "cases": [r.as_dict() for r in results]}


def report_markdown(report: dict) -> str:
    """``report.md``: a header line and one table row per case, then per-value details."""
    lines = ["# gearbox_mbs validation report", "",
             f"{report['date_utc']} · `{report['command_line']}` · gearbox_mbs {report['version']} · "
             f"Python {report['python']} · numpy {report['numpy']} · {report['machine']}", "",
             f"**{report['n_pass']}/{report['n_cases']} cases within band** ({report['n_fail']} out of band, "
             f"{report['n_error']} errors) in {report['seconds']:.1f} s.", "",
             "| case | source | metric | ours | reference | deviation | band | result | s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in report["cases"]:
        res = {"pass": "pass", "fail": "**FAIL**", "error": f"**ERROR**: {c['message']}"}[c["status"]]
        lines.append("| " + " | ".join(_cell(x) for x in (
            f"`{c['name']}`", c["source"], c["metric"], _values(c["ours"]), _values(c["reference"]),
            _deviation_text(c), c["band_text"], res,
            f"{c['seconds']:.2f}")) + " |")
    lines += ["", "## Details", ""]
    for c in report["cases"]:
        lines.append(f"### `{c['name']}` — {c['title']}")
        lines.append("")
        reason = f" ({c['band_reason']})" if c["band_reason"] else ""
        lines.append(f"Source: {c['source']}. Metric: {c['metric']}. Band: {c['band_text']}{reason}. "
                     f"Also checked in: {c['where'] or '–'}.")
        lines.append("")
        for lab, o, ref in zip(c["labels"], c["ours"], c["reference"]):
            lines.append(f"- {lab}: ours {_fmt(o, '.12g')}, reference {_fmt(ref, '.12g')}")
        if c["message"]:
            lines.append(f"- {c['status']}: {c['message']}")
        for w in c["warnings"]:
            lines.append(f"- warning: {w}")
        lines.append("")
    return "\n".join(lines)


def _meta(args, seconds: float) -> dict:
    import numpy as np

    from gearbox_mbs import __version__
    argv = ["gearbox-mbs", "validate"] + (["--cases", args.cases] if args.cases else []) + \
        (["--full"] if args.full else []) + ["--out", str(args.out)]
    return {"date_utc": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "command_line": shlex.join(argv), "version": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "machine": f"{platform.system()} {platform.machine()}",
            "full": bool(args.full), "seconds": seconds}


# --------------------------------------------------------------------------------------------- run
def _list(cases, as_json: bool) -> int:
    rows = []
    for c in cases:
        d = c.describe()
        rows.append({"name": d.pop("name"), "set": "full" if d.pop("full") else "default", **d})
    if as_json:
        emit_json({"command": "validate", "cases": rows})
        return 0
    w = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"  {r['name']:<{w}}  {r['set']:<7}  {r['metric']}  [{r['band_text']}]  — {r['source']}")
    print(f"  ({sum(not c.full for c in cases)} default, {sum(c.full for c in cases)} only with --full or --cases)")
    return 0


def run(args) -> int:
    if args.list:
        cases = list(CASES.values()) if args.cases is None else select_cases(args.cases, full=True)
        return _list(cases, args.json)
    cases = select_cases(args.cases, full=args.full)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ParameterError("--out", str(out), "exists and is not a directory")
    # checked before the cases run: a folder below a regular file cannot be created afterwards
    below = next((p for p in out.parents if p.exists()), None)
    if below is not None and not below.is_dir():
        raise ParameterError("--out", str(out), f"cannot be created: {below} is a file, not a directory")
    from gearbox_mbs.io import check_writable_folder
    check_writable_folder("--out", out)          # a read-only folder: before the cases, not after them
    from tqdm.auto import tqdm

    from gearbox_mbs.io import save_bytes_atomic, save_json_atomic
    t0 = time.perf_counter()
    results = []
    with tqdm(cases, desc="validate", unit="case", disable=args.quiet, file=sys.stderr) as bar:
        for case in bar:
            bar.set_postfix_str(case.name)
            results.append(run_case(case))
    report = report_dict(results, _meta(args, time.perf_counter() - t0))
    md_path, json_path = out / "report.md", out / "report.json"
    report["files"] = {"report_md": str(md_path), "report_json": str(json_path)}
    save_json_atomic(json_path, report)
    save_bytes_atomic(md_path, report_markdown(report).encode())
    if args.json:
        emit_json(report)
    else:
        bad = [f"{r.name} ({r.status})" for r in results if r.status != "pass"]
        tail = f" — out of band/error: {', '.join(bad)}" if bad else ""
        print(f"validate: {report['n_pass']}/{report['n_cases']} cases within band → {md_path}{tail}")
    return 0 if report["all_pass"] else 1
