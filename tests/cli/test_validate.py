"""``gearbox-mbs validate``: the cases agree with their independent references, the report files, bad input,
an out-of-band case and a case that raises."""

import json
import os
import subprocess
import sys
from dataclasses import replace

import pytest

from gearbox_mbs.workflows import validation as vc
from gearbox_mbs.cli import main
from helpers import REPO

ROOT = REPO   # the checkout (models/, docs/)

#: cheap cases (no numba kernel, no Exudyn, no continuation)
FAST = ["iso6336-example1", "path-of-contact", "slice-mean-stiffness", "slice-peak-to-peak", "static-approach",
        "hb-linear-frf", "planetary-modes", "planet-mode", "power-split-statics"]


def _by_name(report):
    return {c["name"]: c for c in report["cases"]}


def test_fast_cases_within_their_references_and_report_files(tmp_path, capsys):
    out = tmp_path / "v"
    assert main(["validate", "--cases", ",".join(FAST), "--out", str(out), "--quiet", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)            # stdout holds exactly one JSON object
    assert rep == json.loads((out / "report.json").read_text())
    assert sorted(p.name for p in out.iterdir()) == ["report.json", "report.md"]   # no temp files left
    assert [c["name"] for c in rep["cases"]] == FAST
    assert rep["all_pass"] and rep["n_pass"] == len(FAST) and rep["n_fail"] == rep["n_error"] == 0
    for c in rep["cases"]:
        # the references are independent (published / closed form / second method): this is physics
        assert c["status"] == "pass", c
        assert c["deviation"] <= c["band"] and len(c["ours"]) == len(c["reference"]) == len(c["labels"]) > 0
        assert c["seconds"] >= 0 and c["source"] and c["band_text"]
    cases = _by_name(rep)
    # checked here too, independently of the registry's band: ISO/TR 6336-30 Example 1 is published to
    # 3 decimals from rounded intermediates (ε_α = 1.549), hence ±0.003 N/(mm·µm)
    assert cases["iso6336-example1"]["ours"] == pytest.approx([17.856, 12.370, 17.465, 14.845], abs=0.003)
    assert cases["iso6336-example1"]["unit"] == "N/(mm·µm)"
    # the path of contact from intersecting circles equals the ISO closed form up to round-off
    assert cases["path-of-contact"]["deviation"] < 1e-10
    md = (out / "report.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == FAST
    assert all("| pass |" in r for r in rows)
    assert f"**{len(FAST)}/{len(FAST)} cases within band**" in md


@pytest.mark.slow      # ≈ 4 s under load: outside the default suite's budget, run in CI's selection
def test_remaining_default_cases_within_band_with_one_line_summary(tmp_path, capsys):
    rest = [n for n in vc.case_names() if n not in FAST]   # continuation, numba RK4, spectra, Exudyn shaft
    out = tmp_path / "v"
    assert main(["validate", "--cases", ",".join(rest), "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert cap.out == f"validate: {len(rest)}/{len(rest)} cases within band → {out / 'report.md'}\n"
    rep = json.loads((out / "report.json").read_text())
    assert all(c["status"] == "pass" for c in rep["cases"]), [(c["name"], c["message"]) for c in rep["cases"]]


def test_unknown_case_is_one_stderr_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "v"
    assert main(["validate", "--cases", "iso6336-example1,no-such-case", "--out", str(out)]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.count("\n") == 1
    assert "--cases" in cap.err and "no-such-case" in cap.err and "iso6336-example1" in cap.err
    assert not out.exists()
    assert main(["validate", "--cases", " , ", "--out", str(out)]) == 2
    assert "--cases" in capsys.readouterr().err and not out.exists()


def test_out_that_is_a_file_is_rejected_before_running(tmp_path, capsys):
    f = tmp_path / "report"
    f.write_text("keep")
    assert main(["validate", "--cases", "planet-mode", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err
    assert f.read_text() == "keep"


def test_list_names_every_case_and_marks_the_full_ones(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    for name, case in vc.CASES.items():
        (line,) = [ln for ln in lines if ln.split()[:1] == [name]]
        assert line.split()[1] == ("full" if case.full else "default")
    assert main(["validate", "--list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)["cases"]
    assert [c["name"] for c in listed] == list(vc.CASES)
    assert {c["name"] for c in listed if c["set"] == "default"} == set(vc.case_names())
    assert {c["name"] for c in listed if c["set"] == "full"} >= {"gearbox-statics", "housing-reduction"}
    assert not (tmp_path / "out").exists()               # listing writes nothing


def test_out_of_band_case_exits_1_and_is_marked_in_the_report(tmp_path, capsys, monkeypatch):
    # a wrong "published" c′ (+0.1 N/(mm·µm), 33 times the rounding band): our 12.3705 must fail
    monkeypatch.setitem(vc.ISO_TR_6336_30_EXAMPLE1, "c_prime", 12.470)
    out = tmp_path / "v"
    assert main(["validate", "--cases", "iso6336-example1,planet-mode", "--out", str(out), "--quiet"]) == 1
    summary = capsys.readouterr().out
    assert summary.startswith("validate: 1/2 cases within band") and "iso6336-example1 (fail)" in summary
    cases = _by_name(json.loads((out / "report.json").read_text()))
    assert cases["iso6336-example1"]["status"] == "fail" and cases["planet-mode"]["status"] == "pass"
    assert cases["iso6336-example1"]["deviation"] == pytest.approx(0.1, abs=0.003)
    (row,) = [ln for ln in (out / "report.md").read_text().splitlines() if ln.startswith("| `iso6336-example1`")]
    assert "**FAIL**" in row


def test_case_that_raises_is_recorded_as_error_without_traceback(tmp_path, capsys, monkeypatch):
    def broken():
        raise RuntimeError("boom: no convergence")

    monkeypatch.setitem(vc.CASES, "planet-mode", replace(vc.CASES["planet-mode"], compute=broken))
    out = tmp_path / "v"
    assert main(["validate", "--cases", "planet-mode,planetary-modes", "--out", str(out), "--json", "--quiet"]) == 1
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    rep = json.loads(cap.out)
    assert rep["n_error"] == 1 and rep["n_pass"] == 1 and not rep["all_pass"]
    err = _by_name(rep)["planet-mode"]
    assert err["status"] == "error" and err["message"] == "RuntimeError: boom: no convergence"
    assert "**ERROR**: RuntimeError: boom" in (out / "report.md").read_text()


def test_importing_the_registry_and_the_command_does_not_import_exudyn():
    code = ("import sys, gearbox_mbs.workflows.validation, gearbox_mbs.cli.validate; "
            "print('exudyn' in sys.modules, 'numba' in sys.modules)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert res.stdout.split() == ["False", "False"]


def test_non_finite_result_fails_and_the_json_stays_standard(tmp_path, capsys, monkeypatch):
    case = vc.CASES["planet-mode"]
    monkeypatch.setitem(vc.CASES, "planet-mode", replace(
        case, compute=lambda: vc.Comparison((float("nan"), 1.0), (1.0, 1.0), ("diverged", "fine"))))
    out = tmp_path / "v"
    assert main(["validate", "--cases", "planet-mode", "--out", str(out), "--json", "--quiet"]) == 1

    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    for text in (capsys.readouterr().out, (out / "report.json").read_text()):
        (c,) = json.loads(text, parse_constant=no_constants)["cases"]
        assert c["status"] == "fail" and c["ours"] == [None, 1.0] and c["deviation"] is None


@pytest.mark.slow
def test_full_only_cases_within_band(tmp_path, capsys):
    """The --full additions (Exudyn gearbox statics and rigid limit, free shaft, housing reduction): ~10 s."""
    full = [n for n in vc.CASES if n not in vc.case_names()]
    assert main(["validate", "--cases", ",".join(full), "--out", str(tmp_path), "--quiet", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in rep["cases"]] == full and all(c["full"] for c in rep["cases"])
    assert all(c["status"] == "pass" for c in rep["cases"]), [(c["name"], c["message"]) for c in rep["cases"]]


def test_planetary_modes_reference_does_not_inherit_a_builder_slip(monkeypatch):
    # the reference must be independent of the model builder: a builder that took the ring inertia
    # twice (a slip both of modal_analysis' routes would share through build_model's B and m_eq) shifts
    # the elastic frequencies by far more than the 1e-9 band, so the case has to fail
    from gearbox_mbs.reduced import planetary

    orig = planetary.build_model
    slipped = lambda p: orig(p.with_(inertia_ring=2.0 * p.inertia_ring))  # noqa: E731
    monkeypatch.setattr(planetary, "build_model", slipped)   # the route inside modal_analysis
    monkeypatch.setattr(vc, "build_model", slipped)          # the case's own route
    res = vc.run_case(vc.CASES["planetary-modes"])
    assert res.status == "fail" and res.deviation > 1e-4, res


def test_out_below_a_file_is_rejected_before_running(tmp_path, capsys, monkeypatch):
    # --out under a regular file cannot be created: refuse before the (possibly long, --full) cases run
    from gearbox_mbs.cli import validate as cmd

    def never(case):
        raise AssertionError(f"case {case.name} ran although --out cannot be written")

    monkeypatch.setattr(cmd, "run_case", never)
    f = tmp_path / "report"
    f.write_text("keep")
    assert main(["validate", "--cases", "planet-mode", "--out", str(f / "sub" / "v"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and str(f) in err
    assert f.read_text() == "keep"
