"""The error-scenario study of seeds 002/003: run the scenario set, read the lines, tabulate beside the seed.

One call (:func:`run_study`, CLI ``gearbox-mbs study``) runs the cases of :data:`CASES` — perfect gears, axis
tilt 0.03°, eccentricity 0.2 mm, lead crowning 0.02 mm with each of them, the two field operating points (and
optionally the tilt sweep) — from the bundled scenario scripts (:mod:`gearbox_mbs.catalog.scenarios`), saves each case's results
file ``OUT/<case>.npz`` (a case whose file already holds a finished run of the same set-up is skipped:
resume), reads every spectral number with :mod:`gearbox_mbs.post.signal` (:func:`case_metrics`) and writes, atomically,

- ``OUT/study_table.csv`` / ``.md`` — the seed's tables (mesh force and housing acceleration at the mesh
  frequency, crowning reductions, low-frequency lines, L/R phase) with our numbers beside the seed's and a
  reason where they differ (:func:`comparison_rows`);
- ``OUT/study_metrics.csv`` — every metric of every case;
- ``OUT/study_*.png`` — figures (:func:`write_figures`).

The module also holds the **one definition of the seed's deviations** (:func:`tilt_deviation`,
:func:`eccentricity_deviation`, :func:`crowning_deviations`, defaults in :data:`SEED_DEVIATIONS`): the scenario
scripts and the sweep adapter (:func:`gearbox_mbs.workflows.sweep_runners.standard_deviations`) both build them here.
It imports no scenario script at module level (they import it).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gearbox_mbs.catalog import load_scenario
from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed_gearbox
from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real, ParameterError
from gearbox_mbs.fem.housing import load_housing
from gearbox_mbs.frequency.harmonic import excitation_lines, harmonic_sweep
from gearbox_mbs.frequency.linearisation import linear_model, loaded_state
from gearbox_mbs.mbs.housing import HOUSING_DAMPING_RATIO, with_damping
from gearbox_mbs.io import (check_writable_folder, DamagedFileError, finite_json, FolderLock, load_npz,
                            remove_stale_temporaries, save_bytes_atomic, save_csv_atomic, save_figure_atomic)
from gearbox_mbs.post import signal as sig
from gearbox_mbs.catalog.gearboxes.seed002_deviations import TILT_DEG
from gearbox_mbs.post.results import Results
from gearbox_mbs.simulation import FORMULATIONS, HOUSINGS, resolve_housing_element, Simulation
from gearbox_mbs.workflows.sweep import case_path, load_records, run_sweep, sweep_from_dict

# ------------------------------------------------------------------------------------------------ cases
MESH = "pinion-gear"
#: study case → bundled scenario script (gearbox_mbs.catalog.scenarios; the seed's cases, in table order)
CASES = {
    "perfect": "baseline",
    "tilt": "tilt_0p03deg",
    "eccentricity": "eccentricity_0p2mm",
    "crowning_tilt": "crowning_tilt",
    "crowning_tip_relief": "crowning_tip_relief",   # ours beside the seed's crowning: + 0.23 mm tip relief
    "crowning_eccentricity": "crowning_eccentricity",
    "field_226hz": "field_226hz",
    "field_177hz": "field_177hz",
}
#: the intermediate tilts of the optional tilt sweep [°] (0 and 0.03° are the cases perfect and tilt)
SWEEP_TILTS_DEG = (0.005, 0.01, 0.015, 0.02, 0.025)
LEVELS = ("test", "coarse", "full")
#: defaults per level: simulated time [s], start of the steady-state window [s]. At the test level (load
#: ramp 0.03 s) 0.1–0.42 s is 0.32 s of steady state: Δf = 3.1 Hz, 2.5 periods of the 7.81 Hz line.
LEVEL_DEFAULTS = {"test": (0.42, 0.1), "coarse": (1.5, 0.3), "full": (1.5, 0.3)}
#: shortest steady-state window [s]: five periods of the 250 Hz mesh frequency (600 rpm, 25 teeth), so that
#: the GMF line of the table can be read at all (shorter runs used to fail only after the simulation)
MIN_STEADY_S = 0.02


def sweep_case_name(tilt_deg: float) -> str:
    return "tilt_" + f"{tilt_deg:g}".replace(".", "p") + "deg"


def expand_cases(names) -> list[str]:
    """Case names in table order; ``"all"`` = :data:`CASES`, ``"tilt_sweep"`` = its intermediate tilts."""
    if isinstance(names, str):
        text, names = names, [n.strip() for n in names.split(",") if n.strip()]
        if not names:
            raise ParameterError("cases", text, "must name at least one case (or 'all')")
    names = list(names) or ["all"]
    out = []
    valid = [*CASES, "all", "tilt_sweep", *(sweep_case_name(t) for t in SWEEP_TILTS_DEG)]
    for n in names:
        if n == "all":
            out += list(CASES)
        elif n == "tilt_sweep":
            out += ["perfect", *(sweep_case_name(t) for t in SWEEP_TILTS_DEG), "tilt"]
        elif n in valid:
            out.append(n)
        else:
            raise ParameterError("cases", n, f"must be one of {valid}")
    return list(dict.fromkeys(out))


@dataclass(frozen=True)
class StudySettings:
    """Model size and time window of a study run.

    Parameters
    ----------
    level : 'test' | 'coarse' | 'full' — model size of the scenario scripts
    housing : 'rigid' | 'coarse' | 'full' — housing model (rigid gives no housing accelerations)
    housing_element : 'tet10' | 'tet4' | None — finite element of the flexible housing; None = the level's
        prediction default (:data:`gearbox_mbs.fem.housing.DEFAULT_GEARBOX_ELEMENT`, tet10: tet4 locks in the
        housing walls). Stored resolved (None for the rigid housing), so runs of two elements never share a table.
    formulation : 'linear' (default: linear FE rotors + nonlinear meshes, condensed; validated against the
        nonlinear one in validation/linear_formulation.md) or 'nonlinear' (geometrically exact spinning beams)
    gear_attachment : 'face_hub' (default: as the seed's FE model, RBE2-like over each half's face width, the
        gear bodies joining the halves), 'face' or 'node' — how the gear halves grip their shafts
        (:func:`gearbox_mbs.catalog.gearboxes.seed002_gearbox.with_attachment`; validation/gear_attachment.md)
    housing_damping_ratio : modal damping ratio of every housing mode [-] (default
        :data:`gearbox_mbs.mbs.housing.HOUSING_DAMPING_RATIO`, 2 %)
    t_end : simulated time [s]; None = the level's default (:data:`LEVEL_DEFAULTS`)
    steady_start : start of the steady-state window [s]; None = the level's default, at most t_end / 2;
        the window t_end − steady_start must be at least :data:`MIN_STEADY_S`
    """

    level: str = "full"
    housing: str = "coarse"
    t_end: float | None = None
    steady_start: float | None = None
    housing_element: str | None = None
    formulation: str = "linear"
    housing_damping_ratio: float = HOUSING_DAMPING_RATIO
    gear_attachment: str = "face_hub"

    def __post_init__(self):
        check_choice("level", self.level, LEVELS)
        check_choice("gear_attachment", self.gear_attachment, seed_gearbox.ATTACHMENTS)
        object.__setattr__(self, "housing_damping_ratio", check_real(
            "housing_damping_ratio", self.housing_damping_ratio, 0.0, 1.0, hi_open=True))
        check_choice("formulation", self.formulation, FORMULATIONS)
        check_choice("housing", self.housing, HOUSINGS)
        object.__setattr__(self, "housing_element", resolve_housing_element(self.housing, self.housing_element))
        t_def, s_def = LEVEL_DEFAULTS[self.level]
        t_end = t_def if self.t_end is None else check_real("t_end", self.t_end, 0.0, 100.0, lo_open=True, unit="s")
        ss = min(s_def, 0.5 * t_end) if self.steady_start is None else \
            check_real("steady_start", self.steady_start, 0.0, t_end, hi_open=True, unit="s")
        if t_end - ss < MIN_STEADY_S:
            raise ParameterError("t_end", t_end, f"must leave a steady window of at least {MIN_STEADY_S} s after "
                                                 f"steady_start = {ss:g} s")
        object.__setattr__(self, "t_end", float(t_end))
        object.__setattr__(self, "steady_start", float(ss))

    def describe(self) -> dict:
        return dataclasses.asdict(self)


def case_setup(name: str, level: str):
    """(gearbox, scenario) of a study case from its scenario script at model size ``level``."""
    if name in CASES:
        mod = load_scenario(CASES[name])
        return mod.gearbox(level), mod.scenario(level)
    for t in SWEEP_TILTS_DEG:
        if name == sweep_case_name(t):
            mod = load_scenario("tilt_0p03deg")
            return mod.gearbox(level), mod.scenario(level, tilt_deg=t)
    raise ParameterError("case", name, f"must be one of {expand_cases('all,tilt_sweep')}")


def results_path(out_dir, name: str) -> Path:
    return Path(out_dir) / f"{name}.npz"


def finished(path: Path, settings: StudySettings) -> bool:
    """True when ``path`` holds a finished (status ok) run of this case with these settings.

    Raises ValueError when it holds a run of other settings (a different level/housing/time window): results
    of two set-ups are never mixed in one table; choose another ``--out``. Also when it is not a study's
    results file (not an .npz, or no study metadata, e.g. written by ``gearbox-mbs run``): the study would
    overwrite a file it did not write. An empty or truncated .npz is run again (one-line notice).
    """
    if not path.is_file():
        return False
    import sys

    try:
        _, meta = load_npz(path)
    except DamagedFileError as err:
        if not err.damaged:       # not an .npz at all, or pickles: not ours
            meta = None
        else:                     # empty / truncated (a copy or a full disk; our own writes are atomic)
            sys.stderr.write(f"study: {err}; the case runs again\n")
            return False
    if not isinstance(meta, dict) or not isinstance(meta.get("study"), dict):
        what = "is not a readable results file" if meta is None else "holds no study metadata (e.g. written by " \
            "`gearbox-mbs run`)"
        raise ValueError(f"{path} {what}: the study would overwrite it; move it away or use another --out")
    if meta["study"].get("settings") not in (None, settings.describe()):
        raise ValueError(f"{path} holds a run with study settings {meta['study']['settings']}, not "
                         f"{settings.describe()}: use another --out (results of two set-ups are not mixed)")
    return meta.get("status") == "ok"


def run_case(name: str, settings: StudySettings, out_dir, quiet: bool = True) -> dict:
    """Run one case and save ``OUT/<name>.npz`` (also when it failed: status 'failed' with partial data)."""
    gb, sc = case_setup(name, settings.level)
    gb = seed_gearbox.with_attachment(gb, settings.gear_attachment)
    sc = sc.with_(t_end=settings.t_end, steady_start=settings.steady_start)
    t0 = time.perf_counter()
    housing = settings.housing
    if housing != "rigid":      # the reduced housing with the study's modal damping
        housing = with_damping(load_housing(housing, element=settings.housing_element), settings.housing_damping_ratio)
    res = Simulation(gb, sc, housing=housing, quiet=quiet, formulation=settings.formulation).run()
    if settings.housing != "rigid":
        res.metadata["housing_erp_w"] = housing_erp(gb, sc, housing)
    res.metadata["housing"] = settings.housing
    res.metadata["housing_damping_ratio"] = None if settings.housing == "rigid" else settings.housing_damping_ratio
    res.metadata["study"] = {"case": name, "script": CASES.get(name, "tilt_0p03deg"),
                             "settings": settings.describe()}
    res.save(results_path(out_dir, name))
    return {"case": name, "status": res.status, "wall_s": time.perf_counter() - t0,
            "steps": res.stats.get("steps"), "message": res.metadata.get("message", "")}


#: GMF harmonics of the housing's equivalent radiated power in the study
ERP_LINES = ("1xGMF", "2xGMF")


def housing_erp(gearbox, scenario, housing) -> dict:
    """Equivalent radiated power of the housing's outer surface [W] at :data:`ERP_LINES` — the harmonic
    response linearised about the loaded static state at the scenario's speed
    (:func:`gearbox_mbs.frequency.harmonic.harmonic_sweep`; air, radiation efficiency 1): the housing's noise
    figure beside the seat accelerations of the time-domain run."""
    st = loaded_state(linear_model(gearbox, scenario, housing=housing))
    lines = [ln for ln in excitation_lines(st) if ln.label in ERP_LINES]
    sw = harmonic_sweep(st, [scenario.speed_rpm], lines=lines, housing_erp=True)
    return {ln.label: float(np.real(sw.channels["erp.housing"][0, j])) for j, ln in enumerate(sw.lines)}


def sweep_case(params: dict, seed: int) -> dict:
    """Runner for :func:`gearbox_mbs.workflows.sweep.run_sweep` (parallel study): one case, results into ``out_dir``."""
    s = StudySettings(level=params["level"], housing=params["housing"], t_end=params["t_end"],
                      steady_start=params["steady_start"], housing_element=params.get("housing_element"),
                      formulation=params.get("formulation", "linear"),
                      housing_damping_ratio=params.get("housing_damping_ratio", HOUSING_DAMPING_RATIO),
                      gear_attachment=params.get("gear_attachment", "face_hub"))
    info = run_case(params["case"], s, params["out_dir"], quiet=True)
    if info["status"] != "ok":
        raise RuntimeError(f"case {params['case']} failed: {info['message']}")
    return {"wall_s_case": info["wall_s"], "steps": info["steps"]}


# ---------------------------------------------------------------------------------------------- metrics
SEED_RPM = 600.0
F_2691_HZ = 26.91    # the seed's "contact-ratio" line, at its 250 Hz mesh frequency (600 rpm)


def case_metrics(res) -> dict:
    """Every number the tables need from one result (all spectra via :mod:`gearbox_mbs.post.signal`).

    Returns a flat dict: ``gmf_hz``, ``f_in_hz``, ``f_out_hz``, ``df_hz`` (bin spacing of the steady
    window); per half h ∈ {L, R}: ``mean_{h}_n`` (mean normal mesh force), ``axial_{h}_n`` (mean axial
    component), ``gmf_{h}_n`` (amplitude at the mesh frequency), ``fout_{h}_n`` / ``fin_{h}_n`` (lines at
    the output / input shaft frequency; NaN when the window cannot resolve them), ``f2691_{h}_n`` (at the
    seed's 26.91 Hz, 600 rpm cases only), ``lf_{h}_hz`` / ``lf_{h}_n`` / ``lf_{h}_label`` (strongest steady
    line below GMF/2 and its gear-line label, 'unexplained' if none fits; lines whose amplitude in the second
    half of the window is < 0.7 of the first half's are start-up transients and skipped), ``lfall_{h}_hz`` /
    ``lfall_{h}_n`` / ``lfall_{h}_decay`` (the strongest line below GMF/2 of any kind and that ratio); ``axial_sum_n``; ``lr_phase_fout_deg`` (phase of
    R against L at f_out); housing (NaN without one): :func:`housing_metrics`.
    """
    info = res.info
    gmf, rpm, t0 = float(info.mesh_frequency_hz), float(info.speed_rpm), float(info.steady_start_s)
    ratios = info.shaft_speed_ratios
    f_in = abs(ratios.get("input", 1.0)) * rpm / 60.0
    f_out = abs(ratios.get("output", 25 / 32)) * rpm / 60.0
    fs = 1.0 / float(res.time[1] - res.time[0])

    def steady(name):
        return sig.steady_window(res[name], fs, t0, t0_s=float(res.time[0]))

    out = {"gmf_hz": gmf, "f_in_hz": f_in, "f_out_hz": f_out, "speed_rpm": rpm}
    xs = {}
    for h in "LR":
        x = xs[h] = steady(f"mesh_force.{MESH}.{h}")
        spec = sig.amplitude_spectrum(x, fs)
        df = spec.df_hz
        out["df_hz"] = df
        out[f"mean_{h}_n"] = float(np.mean(x))
        out[f"axial_{h}_n"] = float(np.mean(steady(f"mesh_force_z.{MESH}.{h}")))
        seed_speed = abs(rpm - SEED_RPM) < 1e-6 and F_2691_HZ >= 3 * df
        # the lines from one least-squares fit of every gear line (no leakage between neighbours,
        # validation/signal.md); a line the window cannot separate from a neighbour reads NaN
        # shaft lines (and their sidebands) only where the window resolves them (≥ 2 bins from DC and apart)
        shafts = {k: f for k, f in (("f2", f_out), ("f1", f_in)) if f >= 2 * df}
        if "f1" in shafts and abs(f_in - f_out) < 1.8 * df:
            del shafts["f1"]
        fit = sig.fit_gear_lines(res.time, res[f"mesh_force.{MESH}.{h}"], gmf, shafts,
                                 t_start_s=t0, fmax_hz=min(2.5 * gmf, 0.45 * fs), other_lines=5,
                                 extra_lines=[sig.GearLine(F_2691_HZ, "26.91Hz", 99)] if seed_speed else ())

        def line(label):
            i = fit.index(label)
            return float(fit.amplitude[i]) if fit.resolved[i] else math.nan
        out[f"gmf_{h}_n"] = line("1xGMF")
        out[f"fout_{h}_n"] = line("1xf2") if "f2" in shafts else math.nan
        out[f"fin_{h}_n"] = line("1xf1") if "f1" in shafts else math.nan
        out[f"f2691_{h}_n"] = line("26.91Hz") if seed_speed else math.nan
        pk = sig.find_peaks(spec, n_peaks=8, fmin_hz=1.5 * df, fmax_hz=0.5 * gmf)
        pk = sig.label_peaks(pk, gmf, {"f1": f_in, "f2": f_out}, df_hz=df)
        # is there a spectral line (a local maximum) within half a bin of 26.91 Hz, or only background?
        near = sig.find_peaks(spec, n_peaks=50, threshold_db=80.0, fmin_hz=F_2691_HZ - 2 * df,
                              fmax_hz=F_2691_HZ + 2 * df)
        out[f"f2691_{h}_peak"] = float(any(abs(p.frequency_hz - F_2691_HZ) <= 0.5 * df for p in near)) \
            if seed_speed else math.nan
        half = x.size // 2

        def decay(f):   # amplitude in the second over the first half of the window (NaN: not resolvable there)
            if half < 8 or f < 4 * fs / half:
                return math.nan
            a1, a2 = (sig.amplitude_spectrum(y, fs).amplitude_at(f, search_bins=1).amplitude
                      for y in (x[:half], x[half:2 * half]))
            return a2 / a1 if a1 > 0 else math.nan
        ranked = sorted(pk, key=lambda p: -p.amplitude)
        top = ranked[0] if ranked else None
        out[f"lfall_{h}_hz"] = top.frequency_hz if top else math.nan
        out[f"lfall_{h}_n"] = top.amplitude if top else math.nan
        out[f"lfall_{h}_decay"] = decay(top.frequency_hz) if top else math.nan
        # the strongest *steady* line: a line that decays to < 0.7 across the window is a start-up transient
        steady_pk = next((p for p in ranked if not decay(p.frequency_hz) < 0.7), None)
        out[f"lf_{h}_hz"] = steady_pk.frequency_hz if steady_pk else math.nan
        out[f"lf_{h}_n"] = steady_pk.amplitude if steady_pk else math.nan
        out[f"lf_{h}_label"] = (steady_pk.label or "unexplained") if steady_pk else ""
    out["axial_sum_n"] = out["axial_L_n"] + out["axial_R_n"]
    out["lr_phase_fout_deg"] = float(np.degrees(sig.cross_phase(xs["L"], xs["R"], fs, f_out))) \
        if len(xs["L"]) / fs >= 2.0 / f_out else math.nan
    out.update(housing_metrics(res, gmf, f_out, steady))
    erp = res.metadata.get("housing_erp_w") or {}
    out["erp_gmf_w"] = float(erp.get("1xGMF", math.nan))
    out["status"] = res.status
    return out


#: the seat of the headline housing number: the seed's sensor is "vibration acceleration at the bearing seat",
#: radial; we read it at the output seats along the line of action (the direction of the mesh force, and so of
#: the dynamic bearing load that drives the seat); the louder of the two output seats is the headline
HEADLINE_SEATS = ("seat-output-a", "seat-output-b")
#: housing directions per seat: global x, y, z; ``loa`` = radial along the line of action (unit vector of the
#: mean transverse mesh force), ``perp`` = radial perpendicular to it
HOUSING_AXES = ("x", "y", "z", "loa", "perp")


def line_of_action_direction(res) -> np.ndarray:
    """(2,) unit vector in the x–y plane along the mean transverse mesh force on the gear (both halves) [-]."""
    w = res.window()
    v = np.array([sum(float(np.mean(res[f"mesh_force_{a}.{MESH}.{h}"][w])) for h in "LR") for a in "xy"])
    n = float(np.hypot(*v))
    return v / n if n > 0 else np.array([0.0, 1.0])


def housing_metrics(res, gmf: float, f_out: float, steady) -> dict:
    """Housing acceleration amplitudes [m/s²] at GMF and f_out for every seat sensor × direction of
    :data:`HOUSING_AXES` (keys ``hacc.<seat>.<axis>.gmf`` / ``.fout``), the headline ``hacc_gmf_ms2`` (radial
    along the line of action at the louder output seat, :data:`HEADLINE_SEATS`) with ``hacc_gmf_channel`` and
    ``hacc_fout_ms2`` (same direction and seat), and ``hacc_max_gmf_ms2`` / ``hacc_max_channel`` (the loudest
    seat × axis). NaN without a flexible housing."""
    seats = sorted({k.split(".")[1] for k in res.channels if k.startswith("housing_acc.")})
    out = dict(hacc_gmf_ms2=math.nan, hacc_gmf_channel="", hacc_fout_ms2=math.nan, hacc_max_gmf_ms2=math.nan,
               hacc_max_channel="")
    if not seats:
        return out
    fs = 1.0 / float(res.time[1] - res.time[0])
    u = line_of_action_direction(res)
    out["loa_angle_deg"] = float(np.degrees(np.arctan2(u[0], u[1])))    # from +y towards +x
    for seat in seats:
        a = {ax: steady(f"housing_acc.{seat}.{ax}") for ax in "xyz"}
        a["loa"] = u[0] * a["x"] + u[1] * a["y"]
        a["perp"] = -u[1] * a["x"] + u[0] * a["y"]
        for ax in HOUSING_AXES:
            spec = sig.amplitude_spectrum(a[ax], fs)
            out[f"hacc.{seat}.{ax}.gmf"] = spec.amplitude_at(gmf).amplitude
            out[f"hacc.{seat}.{ax}.fout"] = spec.amplitude_at(f_out, search_bins=1).amplitude \
                if f_out >= 2 * spec.df_hz else math.nan
    heads = [s for s in HEADLINE_SEATS if s in seats] or seats
    head = max(heads, key=lambda s_: out[f"hacc.{s_}.loa.gmf"])
    out.update(hacc_gmf_ms2=out[f"hacc.{head}.loa.gmf"], hacc_gmf_channel=f"{head}.loa",
               hacc_fout_ms2=out[f"hacc.{head}.loa.fout"])
    loud = max(((s_, ax) for s_ in seats for ax in "xyz"), key=lambda p: out[f"hacc.{p[0]}.{p[1]}.gmf"])
    out.update(hacc_max_gmf_ms2=out[f"hacc.{loud[0]}.{loud[1]}.gmf"], hacc_max_channel=f"{loud[0]}.{loud[1]}")
    return out


# ------------------------------------------------------------------------------------ the seed's numbers
#: the seed's numbers as printed (seed 002 §4, Table 2, §5.1.2; seed 003 tables); text where it gives none
SEED = {
    ("mesh_force_gmf", "tilt"): 7019.0, ("mesh_force_gmf", "crowning_tilt"): 5411.0,
    ("mesh_force_gmf", "eccentricity"): 6371.0, ("mesh_force_gmf", "crowning_eccentricity"): 5273.0,
    ("housing_gmf", "tilt"): 1433.0, ("housing_gmf", "crowning_tilt"): 1207.0,
    ("housing_gmf", "eccentricity"): 1444.0, ("housing_gmf", "crowning_eccentricity"): 1218.0,
    ("crowning_force", "tilt"): 100 * (1 - 5411 / 7019), ("crowning_force", "eccentricity"): 100 * (1 - 5273 / 6371),
    ("crowning_housing", "tilt"): 15.8, ("crowning_housing", "eccentricity"): 15.6,
    ("lf_line", "tilt"): 7.81, ("lf_line", "eccentricity"): 26.91, ("lf_line", "perfect"): 26.91,
    ("lr_phase", "tilt"): 180.0, ("lr_phase", "eccentricity"): 180.0,
    ("gmf", "perfect"): 250.0, ("gmf", "field_226hz"): 226.2, ("gmf", "field_177hz"): 177.13,
}
SEED_NOTES = {
    ("mesh_force_gmf", "tilt"): "seed 002 Table 2", ("housing_gmf", "tilt"): "seed 002 §4.1, §5.1.2",
    ("housing_gmf", "eccentricity"): "seed 002 §4.2, §5.1.2",
    ("crowning_force", "tilt"): "implied by 7019 → 5411 N", ("crowning_force", "eccentricity"): "implied by 6371 → 5273 N",
    ("crowning_housing", "tilt"): "seed 003 (1433 → 1207)", ("crowning_housing", "eccentricity"): "seed 003 (1444 → 1218)",
    ("fout_line", "perfect"): "very low at shaft rpm", ("fout_line", "tilt"): "prominent 7.81 Hz peak",
    ("fout_line", "eccentricity"): "(not the dominant line)",
    ("f2691_line", "perfect"): "present, small", ("f2691_line", "tilt"): "present, less prominent",
    ("f2691_line", "eccentricity"): "dominant",
    ("lf_line", "perfect"): "~26.91 Hz (contact ratio)", ("lf_line", "tilt"): "shaft rotation 7.81 Hz",
    ("lf_line", "eccentricity"): "26.91 Hz (contact ratio)",
    ("lr_phase", "tilt"): "180° (seed 003 also: 'in-phase')", ("lr_phase", "eccentricity"): "180°",
    ("housing_fout", "tilt"): "no significant increase", ("housing_fout", "eccentricity"): "no dominant low-freq.",
    ("mean_ratio", "perfect"): "equal (floating output shaft)", ("axial_sum", "perfect"): "self-cancelling",
    ("mesh_force_gmf", "crowning_tip_relief"): "ours only: crowning_tilt + 0.23 mm long tip relief (loaded-STE optimum)",
    ("housing_gmf", "crowning_tip_relief"): "ours only: crowning_tilt + 0.23 mm long tip relief",
    ("gmf", "perfect"): "GMF 250 Hz (at '300 rpm')", ("gmf", "field_226hz"): "field", ("gmf", "field_177hz"): "field",
}
#: reasons where our number differs from the seed's (kept to what is known; see validation/seed002_study.md)
REASONS = {
    "mesh_force_gmf": "the GMF amplitude is set by the mesh-stiffness fluctuation, damping and modifications of "
                      "each model; the seed gives none of its values (ours: ISO 6336 c_γα·b thin slices, "
                      "ζ = 0.05, no profile relief, our own shaft/bearing data); model size and short window "
                      "of this run",
    "housing_gmf": "our housing is a generic box mesh with our own bearing seats, not the seed's 9,351-node "
                   "casting, its modes damped at the study's ζ (the seed states none), and the sensor is our "
                   "output-seat node, not the seed's node 65181: the GMF transfer differs",
    "housing_none": "no flexible housing in this run (--housing rigid)",
    "housing_erp": "ours only (the seed gives no radiated power): ρc Σ v_n² A/2 over the outer surface of our "
                   "housing mesh, from the harmonic response linearised about the loaded static state at the "
                   "case's speed; radiation efficiency 1 (an upper bound below coincidence)",
    "crowning_force": "in our model the tilt and the eccentricity leave the GMF line within 1 % of the perfect "
                      "gears' (the 0.03° tilt opens the face ends by ±0.063 mm, far less than the ≈ 0.16 mm mean "
                      "tooth deflection under 560 kN·m with the normal stiffness c_γα·b/cos²β_b: full-face contact "
                      "remains), and the 0.02 mm crowning lowers it by about the same amount in both; the seed's "
                      "larger and error-dependent reductions imply edge contact in its model, whose stiffness is "
                      "not given",
    "crowning_housing": "follows the mesh-force reduction through our housing transfer",
    "lf_line": "our eccentric/tilted half turns with the output shaft: the kinematic line is at f_out = "
               "7.81 Hz; the seed's 26.91 Hz is no gear line of 25/32 at 600 rpm and is not reproduced",
    "f2691_line": "26.91 Hz is no gear line of 25/32 at 600 rpm (26.91/7.8125 = 3.44, 26.91/10 = 2.69, "
                  "250/26.91 = 9.29) and the seed gives no formula for it: nothing in our model puts a line there",
    "lr_phase": "agrees",
    "gmf": "the seed's '300 rpm' contradicts its GMF 250 Hz (25 teeth → 600 rpm); we run 600 rpm",
    "resolution": "window too short to resolve the line (Δf ≥ f/2)",
}

QUANTITIES = [  # (key, label, unit)
    ("gmf", "mesh frequency", "Hz"),
    ("mesh_force_gmf", "mesh force at GMF (larger half; L / R)", "N"),
    ("housing_gmf", "housing acceleration at GMF (radial along the line of action, output seat)", "mm/s²"),
    ("housing_max_gmf", "loudest seat × axis: housing acceleration at GMF", "mm/s²"),
    ("housing_erp_gmf", "equivalent radiated power of the housing at GMF (harmonic response at the case's speed)",
     "W"),
    ("crowning_force", "crowning reduction of the mesh force at GMF", "%"),
    ("crowning_housing", "crowning reduction of the housing acceleration at GMF", "%"),
    ("fout_line", "mesh force at the output shaft rotation f_out (L / R)", "N"),
    ("f2691_line", "mesh force at 26.91 Hz (L / R)", "N"),
    ("lf_line", "strongest steady mesh-force line below GMF/2 (half L)", "Hz"),
    ("lr_phase", "L/R phase of the low-frequency fluctuation at f_out", "°"),
    ("housing_fout", "housing acceleration at f_out (radial along the line of action, output seat)", "mm/s²"),
    ("mean_ratio", "mean mesh force R / L", "-"),
    ("axial_sum", "mean axial force L + R (each half ≈ ±F sin β_b)", "N"),
]


def _fmt(v, nd=0) -> str:
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if nd == 0 and 0 < abs(v) < 10:     # small amplitudes (no line): two significant digits, not "0"
        return f"{v:.2g}"
    return f"{v:.{nd}f}"


def _lr(m, key):
    return m.get(f"{key}_L_n", math.nan), m.get(f"{key}_R_n", math.nan)


def _red(a, b):
    return 100.0 * (1.0 - b / a) if a and math.isfinite(a) and math.isfinite(b) else math.nan


def comparison_rows(metrics: dict, settings: StudySettings | None = None, rel_agree: float = 0.10) -> list[dict]:
    """The seed's tables as rows: ``quantity, case, unit, seed, seed_note, ours, ours_L, ours_R, reason``.

    ``metrics`` maps case → :func:`case_metrics` (missing cases give '–'). A numeric seed value counts as
    reproduced when ours is within ``rel_agree`` of it (reason "agrees within 10 %"); otherwise the reason of
    :data:`REASONS` is given.
    """
    rows = []
    no_housing = settings is not None and settings.housing == "rigid"

    def add(key, case, ours=math.nan, lr=(math.nan, math.nan), nd=0, reason=None):
        label, unit = next((lbl, u) for k, lbl, u in QUANTITIES if k == key)
        seed = SEED.get((key, case), math.nan)
        note = SEED_NOTES.get((key, case), "" if math.isfinite(seed) else "not given")
        if case not in metrics and (reason is None or reason != REASONS["housing_none"]):
            reason = "case not run in this study"
        elif reason is None:
            if math.isfinite(seed) and math.isfinite(ours) and key == "gmf":
                reason = "agrees" if abs(ours - seed) <= 1e-3 * seed else REASONS["gmf"]
            elif math.isfinite(seed) and math.isfinite(ours):
                reason = "agrees within 10 %" if abs(ours - seed) <= rel_agree * abs(seed) else REASONS.get(key, "")
            elif math.isfinite(seed) or note not in ("", "not given"):
                reason = REASONS.get(key, "") if not math.isfinite(ours) and key not in ("housing_gmf",) else ""
            else:
                reason = ""
        rows.append(dict(quantity=label, key=key, case=case, unit=unit, seed=seed, seed_note=note,
                         ours=ours, ours_L=lr[0], ours_R=lr[1], reason=reason, nd=nd))

    for case in ("perfect", "field_226hz", "field_177hz"):
        m = metrics.get(case, {})
        add("gmf", case, m.get("gmf_hz", math.nan), nd=2)
    for case in CASES:
        m = metrics.get(case, {})
        lr = _lr(m, "gmf")
        add("mesh_force_gmf", case, max(lr) if all(map(math.isfinite, lr)) else math.nan, lr)
    for case in CASES:
        m = metrics.get(case, {})
        a = 1e3 * m.get("hacc_gmf_ms2", math.nan)
        reason = REASONS["housing_none"] if no_housing else None
        if reason is None and math.isfinite(SEED.get(("housing_gmf", case), math.nan)) and math.isfinite(a):
            seed = SEED[("housing_gmf", case)]
            reason = "agrees within 10 %" if abs(a - seed) <= rel_agree * seed else REASONS["housing_gmf"]
        add("housing_gmf", case, a, reason=reason or "")
    for case in CASES:
        m = metrics.get(case, {})
        add("housing_max_gmf", case, 1e3 * m.get("hacc_max_gmf_ms2", math.nan),
            reason=REASONS["housing_none"] if no_housing else (m.get("hacc_max_channel", "") if m else None))
    for case in CASES:
        m = metrics.get(case, {})
        add("housing_erp_gmf", case, m.get("erp_gmf_w", math.nan), nd=3,
            reason=REASONS["housing_none"] if no_housing else REASONS["housing_erp"])
    for base, crowned in (("tilt", "crowning_tilt"), ("eccentricity", "crowning_eccentricity")):
        m0, m1 = metrics.get(base, {}), metrics.get(crowned, {})
        l0, l1 = _lr(m0, "gmf"), _lr(m1, "gmf")
        f0 = max(l0) if all(map(math.isfinite, l0)) else math.nan
        f1 = max(l1) if all(map(math.isfinite, l1)) else math.nan
        add("crowning_force", base, _red(f0, f1), (_red(l0[0], l1[0]), _red(l0[1], l1[1])), nd=1)
        h = _red(m0.get("hacc_gmf_ms2", math.nan), m1.get("hacc_gmf_ms2", math.nan))
        add("crowning_housing", base, h, nd=1, reason=REASONS["housing_none"] if no_housing else None)
    for case in ("perfect", "tilt", "eccentricity", "crowning_tilt", "crowning_eccentricity"):
        m = metrics.get(case, {})
        lr = _lr(m, "fout")
        add("fout_line", case, max(lr) if all(map(math.isfinite, lr)) else math.nan, lr,
            reason=REASONS["resolution"] if m and not all(map(math.isfinite, lr)) else "")
    for case in ("perfect", "tilt", "eccentricity"):
        m = metrics.get(case, {})
        lr = _lr(m, "f2691")
        if not m:
            reason = None
        elif not all(map(math.isfinite, lr)):
            reason = REASONS["resolution"]
        else:
            peaks = [m.get(f"f2691_{h}_peak") == 1.0 for h in "LR"]
            reason = ("a local spectral maximum at 26.91 Hz in " + "/".join(h for h, p in zip("LR", peaks) if p)
                      + "; " if any(peaks) else "only the spectrum's background at 26.91 Hz, no line; ") \
                + REASONS["f2691_line"]
        add("f2691_line", case, max(lr) if all(map(math.isfinite, lr)) else math.nan, lr, reason=reason)
    for case in ("perfect", "tilt", "eccentricity"):
        m = metrics.get(case, {})
        f = m.get("lf_L_hz", math.nan)
        lbl = m.get("lf_L_label", "")
        seed = SEED.get(("lf_line", case), math.nan)
        reason = None
        if math.isfinite(f):
            ok = abs(f - seed) <= max(0.5 * m.get("df_hz", 0.0), 0.02 * seed)
            fa, dec = m.get("lfall_L_hz", math.nan), m.get("lfall_L_decay", math.nan)
            what = f"; stronger: {fa:.2f} Hz ({m.get('lfall_L_n', math.nan):.0f} N), which decays to {dec:.2f} " \
                   "across the window — a start-up transient of a lightly damped mode" \
                if math.isfinite(fa) and abs(fa - f) > 1e-9 else ""
            reason = ("agrees (line at the seed's frequency)" if ok else
                      f"ours: {f:.2f} Hz ({lbl}, {m.get('lf_L_n', math.nan):.0f} N); " + REASONS["lf_line"]) + what
        elif m:
            fa, dec = m.get("lfall_L_hz", math.nan), m.get("lfall_L_decay", math.nan)
            reason = "no steady line below GMF/2 in our model" + (
                f" (only {fa:.2f} Hz, {m.get('lfall_L_n', math.nan):.0f} N, decaying to {dec:.2f} across the "
                "window: a start-up transient)" if math.isfinite(fa) else "") + "; the seed's 26.91 Hz is not reproduced"
        add("lf_line", case, f, nd=2, reason=reason)
    for case in ("tilt", "eccentricity"):
        m = metrics.get(case, {})
        ph = m.get("lr_phase_fout_deg", math.nan)
        reason = None
        if math.isfinite(ph):
            reason = "agrees within 10°" if abs(abs(ph) - 180.0) <= 10.0 else \
                "ours differs from anti-phase; see validation/seed002_study.md"
        add("lr_phase", case, ph, nd=1, reason=reason)
    for case in ("perfect", "tilt", "eccentricity"):
        m = metrics.get(case, {})
        a = 1e3 * m.get("hacc_fout_ms2", math.nan)
        add("housing_fout", case, a, nd=1, reason=REASONS["housing_none"] if no_housing else
            ("" if not math.isfinite(a) else f"{a:.1f} vs {1e3 * m.get('hacc_gmf_ms2', math.nan):.0f} mm/s² at GMF"))
    m = metrics.get("perfect", {})
    lr = _lr(m, "mean")
    add("mean_ratio", "perfect", lr[1] / lr[0] if m else math.nan, lr, nd=5, reason="")
    ax = (m.get("axial_L_n", math.nan), m.get("axial_R_n", math.nan))
    add("axial_sum", "perfect", m.get("axial_sum_n", math.nan), ax, reason="")
    return rows


def table_csv_rows(rows: list[dict]) -> list[dict]:
    keep = ("quantity", "case", "unit", "seed", "seed_note", "ours", "ours_L", "ours_R", "reason")
    return [{k: (r[k] if not (isinstance(r[k], float) and not math.isfinite(r[k])) else "") for k in keep}
            for r in rows]


def _housing_label(settings: StudySettings) -> str:
    """'coarse tet10', 'full tet4', 'rigid'."""
    return settings.housing if settings.housing_element is None else f"{settings.housing} {settings.housing_element}"


def table_markdown(rows: list[dict], settings: StudySettings | None = None, wall: dict | None = None) -> str:
    """The comparison table as Markdown: ours, ours L and ours R beside the seed; a reason longer than a short
    phrase is written once below the table as a numbered note and referred to by its number."""
    lines = []
    if settings is not None:
        damp = "" if settings.housing == "rigid" else f", housing modes damped at ζ = {100 * settings.housing_damping_ratio:g} %"
        lines.append(f"Study run: level `{settings.level}`, housing `{_housing_label(settings)}`{damp}, gear "
                     f"attachment `{settings.gear_attachment}`, "
                     f"{settings.formulation} formulation, t_end {settings.t_end:g} s, steady-state window from "
                     f"{settings.steady_start:g} s.\n")
    lines += ["| quantity | case | seed | ours | ours L | ours R | unit | reason where they differ |",
              "|---|---|---|---|---|---|---|---|"]
    notes: dict[str, int] = {}
    for r in rows:
        nd = r["nd"]
        seed = _fmt(r["seed"], 2 if r["key"] in ("lf_line", "gmf") else (1 if r["unit"] in ("%", "°") else 0))
        if r["seed_note"] and r["seed_note"] != "not given":
            seed = r["seed_note"] if seed == "–" else f"{seed} ({r['seed_note']})"
        nd_lr = 0 if r["key"] == "mean_ratio" else nd
        has_lr = any(math.isfinite(v) for v in (r["ours_L"], r["ours_R"]))
        lr = (_fmt(r["ours_L"], nd_lr), _fmt(r["ours_R"], nd_lr)) if has_lr else ("", "")
        reason = r["reason"] or ""
        if len(reason) > 70:
            reason = f"note {notes.setdefault(reason, len(notes) + 1)}"
        lines.append(f"| {r['quantity']} | {r['case']} | {seed} | {_fmt(r['ours'], nd)} | {lr[0]} | {lr[1]} | "
                     f"{r['unit']} | {reason} |")
    if notes:
        lines.append("\nNotes:\n")
        lines += [f"{i}. {text}" for text, i in notes.items()]
    return "\n".join(lines) + "\n"


def housing_table_rows(metrics: dict) -> list[dict]:
    """Every seat × direction of :data:`HOUSING_AXES`: amplitude at GMF and at f_out [mm/s²] per case."""
    rows = []
    for case, m in metrics.items():
        seats = sorted({k.split(".")[1] for k in m if k.startswith("hacc.")})
        for seat in seats:
            row = {"case": case, "seat": seat}
            for ax in HOUSING_AXES:
                row[f"{ax}_gmf_mm_s2"] = 1e3 * m[f"hacc.{seat}.{ax}.gmf"]
                row[f"{ax}_fout_mm_s2"] = 1e3 * m[f"hacc.{seat}.{ax}.fout"]
            rows.append(row)
    return rows


def housing_table_markdown(metrics: dict) -> str:
    """The seat × direction table at GMF [mm/s²] (x, y, z global; loa = radial along the line of action,
    perp = radial across it; the headline is loa at the louder output seat)."""
    lines = ["| case | seat | x | y | z | radial, line of action | radial, across it |", "|---|---|---|---|---|---|---|"]
    for r in housing_table_rows(metrics):
        lines.append(f"| {r['case']} | {r['seat']} | " + " | ".join(f"{r[f'{ax}_gmf_mm_s2']:.0f}" for ax in HOUSING_AXES)
                     + " |")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------------------------- figures
def figure_gmf(metrics: dict, settings: StudySettings | None = None):
    """Mesh force at GMF per half (L and R each beside the seed's number) and the housing acceleration at GMF
    (headline: radial along the line of action at the output seat; and the loudest seat × axis), log scale."""
    from matplotlib.figure import Figure
    cases = [c for c in CASES if c in metrics]
    x = np.arange(len(cases))
    fig = Figure(figsize=(11, 8), layout="constrained")
    a1, a2 = fig.subplots(2, 1)
    w = 0.27
    for i, h in enumerate("LR"):
        a1.bar(x + (i - 1) * w, [metrics[c][f"gmf_{h}_n"] / 1e3 for c in cases], w, label=f"ours, half {h}")
    a1.bar(x + w, [SEED.get(("mesh_force_gmf", c), np.nan) / 1e3 for c in cases], w, color="k",
           label="seed 002/003 (one value per case)")
    a2.bar(x - w / 2, [1e3 * metrics[c]["hacc_gmf_ms2"] for c in cases], w, color="C2",
           label="ours: radial along the line of action, output seat")
    a2.bar(x + w / 2, [1e3 * metrics[c].get("hacc_max_gmf_ms2", np.nan) for c in cases], w, color="C4",
           label="ours: loudest seat × axis")
    a2.bar(x + 1.5 * w, [SEED.get(("housing_gmf", c), np.nan) for c in cases], w, color="k",
           label="seed 002/003 (bearing seat, radial)")
    a1.set_ylabel("mesh force at GMF [kN]")
    a2.set_ylabel("housing acceleration at GMF [mm/s²]")
    a2.set_yscale("log")
    vals = [b.get_height() for b in a2.patches if np.isfinite(b.get_height()) and b.get_height() > 0]
    if vals:    # whole decades around every bar (a log axis would otherwise cut the short bars)
        a2.set_ylim(10 ** math.floor(math.log10(min(vals)) - 0.3), 10 ** math.ceil(math.log10(max(vals)) + 0.2))
    for a, fmt in ((a1, "{:.1f}"), (a2, "{:.0f}")):
        for b in a.patches:
            h = b.get_height()
            if np.isfinite(h) and h > 0:
                a.annotate(fmt.format(h), (b.get_x() + b.get_width() / 2, h), ha="center", va="bottom",
                           fontsize=6, xytext=(0, 1), textcoords="offset points")
        a.set_xticks(x, cases, rotation=15)
        a.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        a.grid(axis="y", alpha=0.3, which="both")
    if settings is not None:
        damp = "" if settings.housing == "rigid" else f", ζ_housing {100 * settings.housing_damping_ratio:g} %"
        fig.suptitle(f"seed 002/003 study — level {settings.level}, {settings.formulation} formulation, gear "
                     f"attachment {settings.gear_attachment}, housing {_housing_label(settings)}{damp}, "
                     f"t_end {settings.t_end:g} s", fontsize=10)
    return fig


def _steady(res, name):
    fs = 1.0 / float(res.time[1] - res.time[0])
    return sig.steady_window(res[name], fs, float(res.info.steady_start_s), t0_s=float(res.time[0])), fs


def _mark(ax, f, label):
    """A vertical line at f [Hz] labelled inside the axes (no clipped text on log or linear axes)."""
    ax.axvline(f, color="k", ls=":", lw=1)
    ax.text(f, 0.97, " " + label, fontsize=7, rotation=90, va="top", ha="right",
            transform=ax.get_xaxis_transform())


def figure_low_frequency(results: dict):
    """Mesh-force spectra 0 … 60 Hz of both halves for perfect gears, tilt and eccentricity (log amplitude)."""
    from matplotlib.figure import Figure

    names = [c for c in ("perfect", "tilt", "eccentricity") if c in results]
    fig = Figure(figsize=(10, 3.0 * max(len(names), 1)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(len(names), 1), 1, sharex=True))
    for ax, c in zip(axes, names):
        res = results[c]
        for h in "LR":
            x, fs = _steady(res, f"mesh_force.{MESH}.{h}")
            sp = sig.amplitude_spectrum(x, fs)
            k = sp.frequency_hz <= 60.0
            ax.semilogy(sp.frequency_hz[k], np.maximum(sp.amplitude[k], 1e-6), lw=1, label=f"half {h}")
        f_out = res.info.shaft_frequency_hz("output")
        _mark(ax, f_out, f"f_out {f_out:.2f} Hz")
        _mark(ax, F_2691_HZ, "seed 26.91 Hz")
        ax.set_ylabel("amplitude [N]")
        ax.set_title(f"{c}: mesh force spectrum, steady window", fontsize=9)
        ax.legend(fontsize=8, loc="lower right")
        ax.grid(alpha=0.3, which="both")
    axes[-1].set_xlabel("frequency [Hz]")
    return fig


def figure_housing_spectrum(results: dict):
    """Housing acceleration spectra 0 … 2.2 GMF (log amplitude) at every seat, radial along the line of action,
    for perfect gears and the tilt; the seed's 1433 mm/s² at GMF as a star."""
    from matplotlib.figure import Figure

    names = [c for c in ("perfect", "tilt") if c in results]
    fig = Figure(figsize=(10, 3.4 * max(len(names), 1)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(len(names), 1), 1, sharex=True))
    for ax, c in zip(axes, names):
        res = results[c]
        gmf = float(res.info.mesh_frequency_hz)
        u = line_of_action_direction(res)
        seats = sorted({k.split(".")[1] for k in res.channels if k.startswith("housing_acc.")})
        for seat in seats:
            ax_, fs = _steady(res, f"housing_acc.{seat}.x")
            ay_, _ = _steady(res, f"housing_acc.{seat}.y")
            sp = sig.amplitude_spectrum(u[0] * ax_ + u[1] * ay_, fs)
            k = sp.frequency_hz <= 2.2 * gmf
            ax.semilogy(sp.frequency_hz[k], np.maximum(1e3 * sp.amplitude[k], 1e-3), lw=0.9, label=seat)
        seed = SEED.get(("housing_gmf", c))
        if seed:
            ax.plot([gmf], [seed], "k*", ms=11, label=f"seed {seed:.0f} mm/s²")
        for n in (1, 2):
            _mark(ax, n * gmf, f"{n}×GMF")
        ax.set_ylabel("acceleration [mm/s²]")
        ax.set_title(f"{c}: housing acceleration at the seats, radial along the line of action", fontsize=9)
        ax.legend(fontsize=7, loc="lower right", ncol=2)
        ax.grid(alpha=0.3, which="both")
    axes[-1].set_xlabel("frequency [Hz]")
    return fig


def figure_mesh_force_time(results: dict):
    """Mesh force of both halves against time for perfect gears and the tilt, three panels per case: the whole
    run (the load ramp), its mean over one mesh period in the steady window (the start-up transient, the
    7.81 Hz modulation of the tilt, L against R), and five mesh periods (the GMF ripple of each half)."""
    from matplotlib.figure import Figure

    names = [c for c in ("perfect", "tilt") if c in results]
    fig = Figure(figsize=(15, 3.2 * max(len(names), 1)), layout="constrained")
    axes = np.atleast_2d(fig.subplots(max(len(names), 1), 3))
    for row, c in zip(axes, names):
        res = results[c]
        t = np.asarray(res.time)
        t0, gmf = float(res.info.steady_start_s), float(res.info.mesh_frequency_hz)
        n_per = max(int(round(1.0 / (gmf * float(t[1] - t[0])))), 1)
        w = t >= t0
        z = (t >= t0) & (t <= t0 + 5.0 / gmf)
        for i, h in enumerate("LR"):
            f = np.asarray(res[f"mesh_force.{MESH}.{h}"]) / 1e3
            row[0].plot(t, f, lw=0.4, color=f"C{i}", label=f"half {h}")
            mean = np.convolve(f[w], np.ones(n_per) / n_per, mode="valid")
            row[1].plot(t[w][n_per // 2:n_per // 2 + mean.size], mean, lw=1.0, color=f"C{i}", label=f"half {h}")
            row[2].plot(1e3 * (t[z] - t0), f[z], lw=1.0, color=f"C{i}", label=f"half {h}")
        row[0].axvspan(t0, t[-1], color="0.93", zorder=0, label="steady window")
        row[0].set_title(f"{c}: whole run", fontsize=9)
        row[1].set_title(f"{c}: steady window, mean over one mesh period", fontsize=9)
        row[2].set_title(f"{c}: five mesh periods from {t0:g} s", fontsize=9)
        row[0].set_xlabel("time [s]")
        row[1].set_xlabel("time [s]")
        row[2].set_xlabel(f"time after {t0:g} s [ms]")
        for a in row:
            a.set_ylabel("mesh force [kN]")
            a.ticklabel_format(axis="y", useOffset=False)
            a.legend(fontsize=7, loc="lower right")
            a.grid(alpha=0.3)
    return fig


def figure_tilt_sweep(metrics: dict):
    """Mesh force at GMF and at f_out against the tilt (cases perfect, the sweep tilts, tilt)."""
    from matplotlib.figure import Figure
    pts = [(0.0, "perfect"), *((t, sweep_case_name(t)) for t in SWEEP_TILTS_DEG), (TILT_DEG, "tilt")]
    pts = [(t, c) for t, c in pts if c in metrics]
    fig = Figure(figsize=(10, 4))
    a1, a2 = fig.subplots(1, 2)
    t = [p[0] for p in pts]
    for h in "LR":
        a1.plot(t, [metrics[c][f"gmf_{h}_n"] for _, c in pts], "o-", label=f"half {h}")
        a2.plot(t, [metrics[c][f"fout_{h}_n"] for _, c in pts], "o-", label=f"half {h}")
    a1.set_ylabel("mesh force at GMF [N]")
    a2.set_ylabel("mesh force at f_out [N]")
    for a in (a1, a2):
        a.set_xlabel("tilt of half L of the output gear [°]")
        a.legend()
    fig.tight_layout()
    return fig


def write_figures(out_dir, metrics: dict, results: dict, settings: StudySettings | None = None) -> list[str]:
    """``study_gmf.png``, ``study_low_frequency.png``, ``study_mesh_force_time.png``, with a flexible housing
    ``study_housing_spectrum.png``, and (with the sweep cases) ``study_tilt_sweep.png``."""
    out = Path(out_dir)
    paths = []
    if any(c in metrics for c in CASES):
        paths.append(save_figure_atomic(figure_gmf(metrics, settings), out / "study_gmf.png"))
    if any(c in results for c in ("perfect", "tilt", "eccentricity")):
        paths.append(save_figure_atomic(figure_low_frequency(results), out / "study_low_frequency.png"))
    if any(c in results for c in ("perfect", "tilt")):
        paths.append(save_figure_atomic(figure_mesh_force_time(results), out / "study_mesh_force_time.png"))
        if any(k.startswith("housing_acc.") for c in ("perfect", "tilt") if c in results for k in results[c].channels):
            paths.append(save_figure_atomic(figure_housing_spectrum(results), out / "study_housing_spectrum.png"))
    if sum(sweep_case_name(t) in metrics for t in SWEEP_TILTS_DEG) >= 2:
        paths.append(save_figure_atomic(figure_tilt_sweep(metrics), out / "study_tilt_sweep.png"))
    return [str(p) for p in paths]


# --------------------------------------------------------------------------------------------- the study
@dataclass
class StudyReport:
    """Outcome of :func:`run_study`: folders, files, per-case status and wall times [s]."""

    out_dir: Path
    settings: StudySettings
    cases: dict
    table_csv: Path
    table_md: Path
    metrics_csv: Path
    figures: list
    rows: list
    wall_s: float
    housing_csv: Path | None = None     # every seat × direction (a flexible housing only)
    housing_md: Path | None = None

    def to_dict(self) -> dict:
        """The report as JSON-ready data; a number that is not available (NaN) becomes None (JSON null: JSON has
        no NaN, and strict parsers reject the token Python would print)."""

        return finite_json(dict(out=str(self.out_dir), settings=self.settings.describe(), cases=self.cases,
                                table_csv=str(self.table_csv), table_md=str(self.table_md),
                                metrics_csv=str(self.metrics_csv), figures=self.figures, wall_s=self.wall_s,
                                housing_csv=str(self.housing_csv) if self.housing_csv else None,
                                housing_md=str(self.housing_md) if self.housing_md else None,
                                table=[{k: v for k, v in r.items() if k != "nd"} for r in self.rows]))


def run_study(cases="all", settings: StudySettings | None = None, out_dir="out/study", *, workers: int = 1,
              quiet: bool = False, figures: bool = True) -> StudyReport:
    """Run the study cases (skipping finished ones) and write the tables and figures.

    Parameters
    ----------
    cases : str or list — case names, ``"all"`` (:data:`CASES`), ``"tilt_sweep"``
    settings : :class:`StudySettings` (default: coarse level, coarse housing, 1.5 s)
    out_dir : output folder
    workers : parallel worker processes (>1: the local executor of :mod:`gearbox_mbs.workflows.sweep`) [-]
    quiet : no progress bar
    figures : also write the PNG figures
    """
    t_start = time.perf_counter()
    settings = settings or StudySettings()
    if not isinstance(settings, StudySettings):
        raise ParameterError("settings", type(settings).__name__, "must be a StudySettings or None")
    workers = check_int("workers", workers, 1, 64)
    names = expand_cases(cases)
    figures = check_bool("figures", figures)
    quiet = check_bool("quiet", quiet)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError("out_dir", str(out), "exists and is not a folder")
    check_writable_folder("out_dir", out)
    with FolderLock(out, "out_dir"):
        remove_stale_temporaries(out)   # left by a killed run (we hold the folder's lock)
        return _run_study_locked(names, settings, out, workers, quiet, figures, t_start)


def _run_study_locked(names, settings, out: Path, workers: int, quiet: bool, figures: bool, t_start: float):
    info = {n: {"status": "ok", "skipped": True, "wall_s": 0.0} for n in names if finished(results_path(out, n), settings)}
    todo = [n for n in names if n not in info]
    if todo and settings.housing != "rigid":
        # reduce the housing once here (first time: ≈ 30–40 s for coarse tet10, then cached) instead of in
        # every worker at the same time
        load_housing(settings.housing, element=settings.housing_element)
    if todo and workers > 1 and len(todo) > 1:
        info.update(_run_parallel(todo, settings, out, workers, quiet))
    elif todo:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(names), initial=len(names) - len(todo), desc="study", unit="case", disable=quiet,
                   dynamic_ncols=True)
        try:
            for n in todo:
                bar.set_postfix_str(n)
                r = run_case(n, settings, out, quiet=True)
                info[n] = {"status": r["status"], "skipped": False, "wall_s": r["wall_s"], "message": r["message"]}
                bar.update(1)
        finally:
            bar.close()
    results, metrics = {}, {}
    for n in names:
        p = results_path(out, n)
        if p.is_file():
            res = Results.load(p)
            if res.ok:
                results[n] = res
                metrics[n] = case_metrics(res)
                info[n].setdefault("wall_s_run", res.stats.get("wall_s"))
    rows = comparison_rows(metrics, settings)
    csv = save_csv_atomic(out / "study_table.csv", table_csv_rows(rows),
                          ["quantity", "case", "unit", "seed", "seed_note", "ours", "ours_L", "ours_R", "reason"])
    md = save_bytes_atomic(out / "study_table.md", table_markdown(rows, settings).encode())
    hrows = housing_table_rows(metrics)
    hcsv = hmd = None
    if hrows:
        hcsv = save_csv_atomic(out / "study_housing.csv", hrows, list(hrows[0]))
        hmd = save_bytes_atomic(out / "study_housing.md", housing_table_markdown(metrics).encode())
    mrows = [{"case": n, **m} for n, m in metrics.items()]
    fields = ["case"] + sorted({k for m in metrics.values() for k in m})
    mcsv = save_csv_atomic(out / "study_metrics.csv", mrows, fields)
    figs = write_figures(out, metrics, results, settings) if figures and metrics else []
    return StudyReport(out, settings, {n: info[n] for n in names}, csv, md, mcsv, figs, rows,
                       time.perf_counter() - t_start, hcsv, hmd)


def _run_parallel(todo, settings: StudySettings, out: Path, workers: int, quiet: bool) -> dict:
    """Run ``todo`` on the sweep engine's local process pool (one case per task); records in OUT/sweep/."""
    sw = sweep_from_dict({"name": "study", "runner": "gearbox_mbs.workflows.study:sweep_case",
                          "base": {"level": settings.level, "housing": settings.housing, "t_end": settings.t_end,
                                   "steady_start": settings.steady_start, "out_dir": str(out.resolve()),
                                   "formulation": settings.formulation,
                                   "housing_damping_ratio": settings.housing_damping_ratio,
                                   "gear_attachment": settings.gear_attachment,
                                   **({"housing_element": settings.housing_element}
                                      if settings.housing_element is not None else {})},
                          "list": {"case": list(todo)}})
    for c in sw.cases():   # a record without its results file (deleted): run it again
        case_path(out / "sweep", c.id).unlink(missing_ok=True)
    run_sweep(sw, out / "sweep", workers=min(workers, len(todo)), quiet=quiet, write_plots=False)
    recs = {r["varied"]["case"]: r for r in load_records(out / "sweep").values() if r["varied"].get("case") in todo}
    return {n: {"status": recs.get(n, {}).get("status", "missing"), "skipped": False,
                "wall_s": recs.get(n, {}).get("wall_s", math.nan), "message": recs.get(n, {}).get("error", "")}
            for n in todo}
