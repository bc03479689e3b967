"""Speed benchmark against ROSS: the identical time-response case in both codes, interleaved in one run.

Case (:mod:`gearbox_mbs.catalog.gearboxes.ross_reference_rotor`, ``time_case``): the spur-geared two-shaft rotor at
1000 rpm, rotating unbalance force and torque ripple on gear 1, bearing and mesh damping, Newmark
(β = 1/4, γ = 1/2), 0.2 s simulated; constant mesh stiffness at Δt = 5·10⁻⁵ s and ROSS's
potential-energy TVMS at Δt = 1·10⁻⁵ s.

Timed (wall clock of the integration only; model building and first-call costs reported apart), in rounds
A B C D A B C D … per case (``--repeat`` rounds), so that a change of the machine's load hits every code alike:

* A — ROSS 3.1.0 ``MultiRotor.time_response(..., method="newmark")``, 10 Timoshenko elements per shaft (132 DOF),
  in a persistent process of its own venv (``validation/ross_side.py --serve``: rotor built and its numba
  Newmark loop compiled once, before the rounds);
* B — ours: the reference rotor as a :class:`~gearbox_mbs.inputs.train.GearTrain` through the general linear
  formulation (:func:`gearbox_mbs.mbs.linear_model.assemble_linear_model`, Craig–Bampton condensation at
  ``--cutoff-hz``), integrated by :func:`~gearbox_mbs.mbs.linear_model.integrate_linear` (Exudyn's Newmark) —
  :func:`gearbox_mbs.workflows.ross_reference.time_response`;
* C — the same without condensation (the full FE system);
* D — the numpy Newmark of B's matrices (the independent check of B; rank-one mesh update per step) —
  :func:`gearbox_mbs.workflows.ross_reference.newmark_time_response`.

Printed: ``uptime`` before and after, per code the best and median wall time and ms per step, the ratio
ROSS / ours of the best times (> 1: ours faster) and of each round, Newton iterations per step, and the largest RMS
difference to ROSS over gear-1 x, y and the mesh deflection (the accuracy at which the speed is compared).
Both codes run with one BLAS thread (``--threads=N`` to change).

Usage::

    PYTHONPATH=. python validation/perf/ross_benchmark.py [--elements 20] [--repeat 3] [--t-end 0.2]
        [--cutoff-hz HZ] [--ross-python PATH] [--out-json FILE]

ROSS runs in its own venv (``validation/perf/ross_env.sh`` creates one if none is given or found).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

if __name__ == "__main__":      # one BLAS/numba thread for both codes (set before numpy is imported)
    _t = "1"
    for _a in sys.argv:
        if _a.startswith("--threads="):
            _t = _a.split("=", 1)[1]
    for _k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ[_k] = _t

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from gearbox_mbs.catalog.gearboxes import ross_reference_rotor as R  # noqa: E402
from gearbox_mbs.io import save_json_atomic  # noqa: E402
from gearbox_mbs.workflows import ross_reference as X  # noqa: E402
from ross_compare import ross_python  # noqa: E402
from bench import uptime  # noqa: E402  (validation/perf/bench.py, beside this script)

CHANNELS = ("gear1.x", "gear1.y", "mesh_deflection")


class RossServer:
    """``ross_side.py --serve`` in the ROSS venv: one timed run per request."""

    def __init__(self, spec: dict, python: str | None, t_end: float):
        self._dir = tempfile.TemporaryDirectory()
        sp = Path(self._dir.name) / "spec.json"
        sp.write_text(json.dumps(spec))
        self.proc = subprocess.Popen([ross_python(python), str(ROOT / "validation" / "ross_side.py"), "--spec", str(sp),
                                      "--out", "-", "--serve", "--t-end", str(t_end)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.info = self._read()

    def _read(self) -> dict:
        while True:                     # ROSS's import prints notices on stdout (C level): skip non-JSON lines
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError(f"ROSS server ended (exit {self.proc.wait()}); see its stderr above")
            if line.startswith("{"):
                return json.loads(line)

    def run(self, kind: str) -> dict:
        self.proc.stdin.write(kind + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.write("quit\n")
            self.proc.stdin.close()
            self.proc.wait(timeout=60)
        self._dir.cleanup()


def _worst(ours, ross) -> float:
    return max(abs(ours["rms"][c] / ross["rms"][c] - 1) for c in CHANNELS) * 100


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="gearbox_mbs vs ROSS: time-response wall time, interleaved")
    ap.add_argument("--elements", type=int, default=20, help="our beam elements per shaft")
    ap.add_argument("--repeat", type=int, default=3, help="rounds per case")
    ap.add_argument("--t-end", type=float, default=None, help="simulated time [s] (default 0.2)")
    ap.add_argument("--cutoff-hz", type=float, default=None, help="condensation cut-off of ours [Hz] (default: "
                    "ross_reference.CUTOFF_HZ of the case, 10 kHz constant, 20 kHz TVMS)")
    ap.add_argument("--ross-python", default=None)
    ap.add_argument("--out-json", default=None)
    ap.add_argument("--threads", default="1", help="BLAS/numba threads for both codes (give as --threads=N)")
    args = ap.parse_args(argv)
    case = R.time_case()
    t_end = args.t_end or case.t_end
    load_before = uptime()
    print(f"uptime before: {load_before}", flush=True)
    ross = RossServer(R.ross_spec(case=case), args.ross_python, t_end)
    rot = R.geared_rotor(args.elements)
    codes = ("ROSS", "ours", "ours-full", "numpy")
    rows, first = [], {}
    try:
        for kind in ("const", "tvms"):
            runs = {c: [] for c in codes}
            r0 = ross.run(kind)                       # round 0 of ROSS gives the TVMS table and gear inertias
            runs["ROSS"].append(r0)
            first[kind] = dict(ross_build_s=r0["build_s"], ross_first_call_s=r0["first_call_s"])
            kw = {}
            if kind == "tvms":
                kw = dict(stiffness_table=X.tvms_table(r0["tvms_theta"], r0["tvms_k"]),
                          gears=tuple((g["mass"], g["Id"], g["Ip"]) for g in r0["gears"]))
            dt = r0["dt"]
            cutoff = X.CUTOFF_HZ[kind] if args.cutoff_hz is None else args.cutoff_hz
            models = {"ours": X.case_model(rot, case, dt, t_end=t_end, cutoff_hz=cutoff, **kw),
                      "ours-full": X.case_model(rot, case, dt, t_end=t_end, cutoff_hz=None, **kw)}
            warm = X.case_model(rot, case, dt, t_end=50 * dt, cutoff_hz=cutoff, **kw)
            X.time_response(rot, case, dt, model=warm)          # first Exudyn call of the process
            for rnd in range(args.repeat):
                if rnd:
                    runs["ROSS"].append(ross.run(kind))
                runs["ours"].append(X.time_response(rot, case, dt, model=models["ours"]))
                runs["ours-full"].append(X.time_response(rot, case, dt, model=models["ours-full"]))
                runs["numpy"].append(X.newmark_time_response(rot, case, dt, model=models["ours"]))
            best_ross = min(r["wall_s"] for r in runs["ROSS"])
            for code in codes:
                rs = runs[code]
                walls = [r["wall_s"] for r in rs]
                best = rs[int(np.argmin(walls))]
                pair = [a["wall_s"] / b["wall_s"] for a, b in zip(runs["ROSS"], rs)] if code != "ROSS" else []
                rows.append(dict(case=kind, code=code, dof=best.get("ndof", best.get("n_coordinates")),
                                 physical_dof=best.get("n_dof", best.get("ndof")), dt=dt, steps=best["steps"],
                                 best_s=min(walls), median_s=float(np.median(walls)), walls=walls,
                                 ms_per_step=1e3 * min(walls) / best["steps"],
                                 ratio=best_ross / min(walls) if code != "ROSS" else None, round_ratios=pair,
                                 newton=best.get("newton_per_step"), status=best.get("status", "ok"),
                                 rms_diff_pct=_worst(best, runs["ROSS"][0]) if code != "ROSS" else None))
        info = ross.info
    finally:
        ross.close()
    load_after = uptime()
    print(f"ROSS {info['ross_version']} (python {info['python']}, numpy {info['numpy']}); ours: python "
          f"{platform.python_version()}, numpy {np.__version__}; {os.cpu_count()} CPUs, BLAS threads "
          f"{os.environ.get('OPENBLAS_NUM_THREADS')} (both codes); simulated {t_end} s; {args.repeat} rounds A B C D per "
          f"case; ours {args.elements} elements per shaft, condensed (ours; cut-off "
          + (f"{args.cutoff_hz:g} Hz" if args.cutoff_hz else
             f"{X.CUTOFF_HZ['const']:g} Hz constant, {X.CUTOFF_HZ['tvms']:g} Hz TVMS") + ") or the full FE system (ours-full)")
    print("ROSS rotor build / first call incl. numba compilation (not timed): " + ", ".join(
        f"{k} {v['ross_build_s']:.2f} / {v['ross_first_call_s']:.2f} s" for k, v in first.items()))
    if not info.get("support", {}).get("mesh_damping_ratio", True):
        print(f"note: ROSS {info['ross_version']} has no mesh damping; accuracy columns compare different models")
    names = {"ROSS": f"ROSS {info['ross_version']}", "ours": "ours (general linear model, condensed)",
             "ours-full": "ours (general linear model, full FE)", "numpy": "ours (numpy Newmark, same matrices)"}
    print("| case | code | DOF integrated | Δt [s] | steps | best [s] | median [s] | ms/step | ROSS/ours (best) | "
          "ROSS/ours per round | Newton/step | max RMS diff to ROSS [%] |")
    print("|" + "---|" * 12)
    for w in rows:
        ratio = "—" if w["ratio"] is None else f"{w['ratio']:.2f}"
        per = "—" if not w["round_ratios"] else " / ".join(f"{x:.2f}" for x in w["round_ratios"])
        diff = "—" if w["rms_diff_pct"] is None else f"{w['rms_diff_pct']:.2f}"
        newton = "—" if w["newton"] in (None, 0.0) else f"{w['newton']:.2f}"
        code = names[w["code"]] if w["status"] == "ok" else f"{names[w['code']]} **{w['status']}**"
        print(f"| {w['case']} | {code} | {w['dof']} | {w['dt']:g} | {w['steps']} | {w['best_s']:.2f} | "
              f"{w['median_s']:.2f} | {w['ms_per_step']:.3f} | {ratio} | {per} | {newton} | {diff} |")
    print(f"uptime after: {load_after}")
    if args.out_json:
        save_json_atomic(args.out_json, dict(rows=rows, ross_version=info["ross_version"], uptime_before=load_before,
                                             uptime_after=load_after, first=first))
    return 0


if __name__ == "__main__":
    sys.exit(main())
