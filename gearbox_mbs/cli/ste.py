"""``gearbox-mbs ste``: loaded static transmission error, face load distribution, K_Hβ and K_Hα of a gear pair
with tooth micro-geometry (quasi-static loaded tooth contact, :mod:`gearbox_mbs.geometry.loaded_contact`).

A pair with β > 0 is taken as a herringbone pair of two helices of ``--face-width`` each (``--single-helix``:
one helix); β = 0 is a spur pair. Modification options act on the drive flanks of the gears chosen by
``--modify`` and on both halves; amounts in µm along the transverse line of action (ISO 21771), lengths in
mm. ``--flank-file`` adds per-flank modifications (JSON list of ``FlankModification`` fields, SI).
"""

from __future__ import annotations

import json
import math

from gearbox_mbs.cli import emit_json
from gearbox_mbs.cli._gear_args import add_pair_arguments, pair_from_args

UM, MM = 1e-6, 1e-3

#: simple modification options: option stem → (FlankModification field, unit factor to SI, lower bound)
_AMOUNTS = {
    "tip-relief-um": ("tip_relief", UM, 0.0),
    "root-relief-um": ("root_relief", UM, 0.0),
    "profile-crowning-um": ("profile_crowning", UM, -1000.0),
    "profile-slope-um": ("profile_slope", UM, -1000.0),
    "lead-crowning-um": ("lead_crowning", UM, -1000.0),
    "helix-slope-um": ("helix_slope", UM, -1000.0),
    "end-relief-um": ("end_relief", UM, 0.0),
}


def add_arguments(p) -> None:
    add_pair_arguments(p)
    p.add_argument("--torque", type=float, required=True, help="pinion torque [N·m] (drive flanks)")
    p.add_argument("--single-helix", action="store_true", help="one helix of --face-width instead of a herringbone pair")
    p.add_argument("--stagger", type=float, default=0.0, help="mesh-phase offset of the right half [cycles] (0)")
    p.add_argument("--shape", choices=("constant", "smooth"), default="constant",
                   help="single-pair stiffness shape along the path (constant: uniform, mean ISO c_γα, the tip "
                        "corners carry it too; smooth: sin² entry/exit ramps to zero, plateau ISO c′)")
    p.add_argument("--slices", type=int, default=40, help="slices per helix (40)")
    p.add_argument("--positions", type=int, default=64, help="mesh phases per mesh cycle (64)")
    p.add_argument("--cycles", type=int, default=None,
                   help="mesh cycles (default 1; with pitch deviations lcm(z1, z2) if ≤ 400, else max(z1, z2))")
    p.add_argument("--harmonics", type=int, default=6, help="mesh orders reported (6)")
    p.add_argument("--coupled", action="store_true",
                   help="couple neighbouring slices with the FE-calibrated λ = 1.9 m_n, φ_b = 0.5")
    p.add_argument("--coupling-length-mm", type=float, default=None,
                   help="slice coupling length λ [mm] (default 0 = uncoupled, 1.9 m_n with --coupled)")
    p.add_argument("--bending-share", type=float, default=None,
                   help="share of the slice compliance in the coupled layer [-] (0.5)")
    p.add_argument("--no-extended-contact", action="store_true",
                   help="contact only on the nominal path [0, ε_α] (no premature/extended corner contact)")
    p.add_argument("--fixed-axial", action="store_true", help="hold the herringbone pinion axially (default: floating)")
    p.add_argument("--modify", choices=("both", "pinion", "gear"), default="both",
                   help="gears the modification options act on (both)")
    for stem, (field, _, lo) in _AMOUNTS.items():
        p.add_argument(f"--{stem}", type=float, default=0.0, help=f"{field.replace('_', ' ')} [µm]")
    for where in ("tip", "root"):
        p.add_argument(f"--{where}-relief-start-diameter-mm", default=None,
                       help=f"diameter where the {where} relief starts [mm]: one value, or 'D_pinion,D_gear' "
                            "with --modify both (default: long relief from the single-contact boundary)")
        p.add_argument(f"--{where}-relief-start-roll-deg", default=None,
                       help=f"roll angle where the {where} relief starts [deg] (same form)")
        p.add_argument(f"--{where}-relief-shape", choices=("linear", "parabolic"), default="linear")
    p.add_argument("--end-relief-length-mm", type=float, default=0.0, help="axial length of the end relief [mm]")
    p.add_argument("--end-relief-shape", choices=("linear", "parabolic"), default="linear")
    p.add_argument("--helix-mismatch-um", type=float, default=0.0,
                   help="equivalent misalignment F_βy [µm]: a lead slope across each helix, centred, with the "
                        "outer ends loaded")
    p.add_argument("--pitch-grade", type=int, default=None,
                   help="draw pitch deviations of both gears from this ISO 1328-1 class (1…11)")
    p.add_argument("--seed", type=int, default=1, help="seed of the pitch-deviation draw (1)")
    p.add_argument("--flank-file", default=None, help="JSON list of FlankModification field dicts (SI) to add")
    p.add_argument("--plot", default=None, help="write a PNG: STE, harmonics, contact pattern, face load")


# ------------------------------------------------------------------------------------------ inputs
def _build_pair(args):
    """The validated pair: herringbone for β > 0 unless --single-helix."""
    from gearbox_mbs.inputs.gears import GearPair, HerringboneGear

    hel = pair_from_args(args)
    if args.beta_deg == 0 or args.single_helix:
        return hel
    gears = []
    for g in (hel.pinion, hel.gear):
        gears.append(HerringboneGear(
            teeth=g.teeth, normal_module=g.normal_module, helix_angle=g.helix_angle, face_width=g.face_width,
            hand_left=g.hand, normal_pressure_angle=g.normal_pressure_angle, profile_shift=g.profile_shift,
            addendum_coef=g.addendum_coef, dedendum_coef=g.dedendum_coef, root_radius_coef=g.root_radius_coef,
            internal=g.internal))
    return GearPair(gears[0], gears[1], center_distance=hel.center_distance)


def _per_gear(option: str, text, gears, convert, layouts):
    """Parse a start option ('V' or 'V_pinion,V_gear') into {gear: SI value}, checked against the active
    profile of each gear (the range is given in the option's unit)."""
    from gearbox_mbs.errors import ParameterError

    if text is None:
        return {g: None for g in gears}
    parts = [s.strip() for s in str(text).split(",")]
    if len(parts) != len(gears):
        raise ParameterError(option, text, f"must give {len(gears)} value(s), one per modified gear "
                                           f"({', '.join(gears)})")
    out = {}
    for gear, s in zip(gears, parts):
        try:
            v = float(s)
        except ValueError:
            raise ParameterError(option, text, "must be a number (or two separated by a comma)") from None
        si, lo, hi, unit = convert(v, layouts[gear])
        if not (lo <= v <= hi) or not math.isfinite(v):
            raise ParameterError(option, v, f"must lie on the active profile of the {gear}: [{lo:.6g}, {hi:.6g}] {unit}")
        out[gear] = si
    return out


def _diameter(v, lay):
    d = sorted(2.0 * math.hypot(lay.rb, r) / MM for r in (lay.rho_sap, lay.rho_tip))
    return v * MM, d[0], d[1], "mm"


def _roll(v, lay):
    xi = sorted(math.degrees(r / lay.rb) for r in (lay.rho_sap, lay.rho_tip))
    return math.radians(v), xi[0], xi[1], "deg"


def _modifications(args, geometry, halves):
    """FlankModification list from the options (checked with the option names) and the pitch-draw info."""
    from gearbox_mbs.errors import ParameterError, check_int, check_real
    from gearbox_mbs.geometry.tooth_modifications import (FlankModification, iso1328_pitch_deviations,
                                                          profile_layout)

    gears = ("pinion", "gear") if args.modify == "both" else (args.modify,)
    layouts = {g: profile_layout(geometry, g) for g in ("pinion", "gear")}
    common = {}
    for stem, (field, unit, lo) in _AMOUNTS.items():
        v = check_real(f"--{stem}", getattr(args, stem.replace("-", "_")), lo, 1000.0, unit="µm")
        if v:
            common[field] = v * unit
    el = check_real("--end-relief-length-mm", args.end_relief_length_mm, 0.0, 0.5 * geometry.face_width / MM,
                    unit="mm (up to half the face width)")
    if common.get("end_relief") and el <= 0:
        raise ParameterError("--end-relief-length-mm", args.end_relief_length_mm, "must be > 0 mm with --end-relief-um")
    starts = {}
    for where in ("tip", "root"):
        d_opt, r_opt = f"--{where}-relief-start-diameter-mm", f"--{where}-relief-start-roll-deg"
        d_txt, r_txt = getattr(args, f"{where}_relief_start_diameter_mm"), getattr(args, f"{where}_relief_start_roll_deg")
        if d_txt is not None and r_txt is not None:
            raise ParameterError(r_opt, r_txt, f"give {d_opt} or {r_opt}, not both")
        starts[where] = (_per_gear(d_opt, d_txt, gears, _diameter, layouts),
                         _per_gear(r_opt, r_txt, gears, _roll, layouts))
    f_by = check_real("--helix-mismatch-um", args.helix_mismatch_um, -1000.0, 1000.0, unit="µm") * UM
    pitch, pitch_info = {}, None
    if args.pitch_grade is not None:
        check_int("--pitch-grade", args.pitch_grade, 1, 11)
        seed = check_int("--seed", args.seed, 0, 2**63 - 1)
        pitch_info = {}
        for i, g in enumerate(("pinion", "gear")):
            pitch[g], pitch_info[g] = iso1328_pitch_deviations(geometry, g, args.pitch_grade, seed + i)
    mods = []
    for g in ("pinion", "gear"):
        for h in halves:
            kw = dict(common) if g in gears else {}
            if g in gears:
                for where in ("tip", "root"):
                    kw[f"{where}_relief_start_diameter"] = starts[where][0][g]
                    kw[f"{where}_relief_start_roll_angle"] = starts[where][1][g]
                    kw[f"{where}_relief_shape"] = getattr(args, f"{where}_relief_shape")
                if common.get("end_relief"):
                    kw.update(end_relief_length=el * MM, end_relief_shape=args.end_relief_shape)
            if g == "pinion" and f_by:
                # F_βy centred on each helix, the outer end (ζ = −b/2 of L, +b/2 of R) loaded
                kw["helix_slope"] = kw.get("helix_slope", 0.0) + (f_by if h == "L" else -f_by)
            if g in pitch:
                kw["pitch_deviation"] = pitch[g]
            mods.append(FlankModification(gear=g, half=h, **kw))
    if args.flank_file is not None:
        mods += _flank_file(args.flank_file, halves)
    return mods, pitch_info


def _flank_file(path, halves):
    from gearbox_mbs.errors import ParameterError
    from gearbox_mbs.geometry.tooth_modifications import FlankModification

    with open(path, encoding="utf-8") as fh:
        try:
            items = json.load(fh)
        except json.JSONDecodeError as err:
            raise ParameterError("--flank-file", str(path), f"is not valid JSON ({err.msg}, line {err.lineno})") from None
    if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
        raise ParameterError("--flank-file", str(path), "must hold a JSON list of objects (FlankModification fields)")
    out = []
    for i, item in enumerate(items):
        try:
            m = FlankModification(**item)
        except TypeError as err:
            raise ParameterError(f"--flank-file[{i}]", sorted(item), f"unknown field ({err})") from None
        except ParameterError as err:
            raise ParameterError(f"--flank-file[{i}].{err.field}", err.value, err.valid) from None
        if m.half not in halves:
            raise ParameterError(f"--flank-file[{i}].half", m.half, f"must be one of {list(halves)} for this pair")
        out.append(m)
    return out


# ------------------------------------------------------------------------------------------ report
def _stats(res, signal, n):
    return {"ste_mean_um": float(signal.mean() / UM), "ste_pp_um": float((signal.max() - signal.min()) / UM),
            "ste_harmonics_um": [float(a / UM) for a in res.harmonics(signal, n)]}


def iso_k_h_beta(f_beta_y: float, c_gamma_beta: float, f_m_per_b: float) -> float:
    """ISO 6336-1 face load factor K_Hβ = 1 + F_βy c_γβ / (2 F_m/b) (≤ 2), else √(2 F_βy c_γβ / (F_m/b)), for
    ``f_beta_y`` [m], ``c_gamma_beta`` [N/m²] (per unit face width) and ``f_m_per_b`` [N/m]."""
    r = abs(f_beta_y) * c_gamma_beta / f_m_per_b
    return 1.0 + 0.5 * r if r <= 2.0 else math.sqrt(2.0 * r)


def ste_report(pair, torque: float, mods, *, n_slices=40, n_positions=64, n_cycles=1, stagger=0.0,
               shape="constant", coupling_length=0.0, bending_share=None, extended_contact=None,
               floating=None, n_harmonics=6, helix_mismatch=0.0):
    """Solve the loaded contact with ``mods`` and without (the error-free reference for K_Hα); returns
    (report dict — the JSON of the command —, result, reference). Arguments as
    :func:`~gearbox_mbs.geometry.loaded_contact.loaded_contact` (SI: ``torque`` [N·m], ``stagger`` [cycles],
    ``coupling_length`` [m], ``helix_mismatch`` F_βy [m] for the ISO comparison value)."""
    from gearbox_mbs.geometry.involute import pair_geometry
    from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
    from gearbox_mbs.geometry.loaded_contact import BENDING_SHARE, k_h_alpha, loaded_contact
    from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices

    if pair.is_herringbone:
        slices = herringbone_slices(pair, n_slices, stagger=stagger, shape=shape, torque=torque)
    else:
        slices = HelixSlices.from_pair(pair, n_slices, shape=shape, torque=torque)
    share = BENDING_SHARE if bending_share is None else bending_share
    kw = dict(n_positions=n_positions, n_cycles=n_cycles, coupling_length=coupling_length, bending_share=share,
              extended_contact=extended_contact, floating=floating)
    res = loaded_contact(slices, torque, mods, **kw)
    ref = loaded_contact(slices, torque, (), **kw) if any(not m.is_zero for m in mods) else res
    geom = pair_geometry(pair)
    iso = iso6336_stiffness(pair, torque=torque, geometry=geom)
    n_hel = len(res.halves)
    f_m_b = 2.0 * torque / geom.d1 / n_hel / geom.face_width      # ISO F_t/b per helix (K_A = K_v = 1)
    lo, hi = res.contact_window
    out = _stats(res, res.approach, n_harmonics)
    out.update({
        "k_h_beta": res.k_h_beta(), "k_h_alpha": k_h_alpha(res, ref),
        "k_h_beta_iso": iso_k_h_beta(helix_mismatch, iso.c_gamma_beta * 1e9, f_m_b),
        "unloaded": _stats(res, res.unloaded, n_harmonics),
        "halves": {h: {"loaded": _stats(res, res.half_approach[h], n_harmonics),
                       "unloaded": _stats(res, res.unloaded_half[h], n_harmonics),
                       "k_h_beta": res.k_h_beta(h), "load_share_mean": float(res.share(h).mean())}
                   for h in res.halves},
        "mesh_stiffness_loaded": float(torque / geom.rb1 / res.approach.mean()),
        "mesh_stiffness_iso": iso.k_mean_transverse * n_hel,
        "peak_line_load": res.peak_line_load,
        "contact_window_base_pitches": [lo, hi], "eps_alpha": geom.eps_alpha,
        "premature_contact_mm": max(0.0, -lo) * geom.p_bt / MM,
        "extended_contact_mm": max(0.0, hi - geom.eps_alpha) * geom.p_bt / MM,
        "roll_angle_deg": [math.degrees(2.0 * math.pi * p / geom.z1) for p in res.mesh_phase],
        "ste_loaded_um": (res.approach / UM).tolist(), "ste_unloaded_um": (res.unloaded / UM).tolist(),
        "face_load": {"zeta_m": res.zeta.tolist(), **{h: res.mean_face_load(h).tolist() for h in res.halves}},
        "torque": torque, "herringbone": pair.is_herringbone, "n_slices": n_slices, "n_positions": n_positions,
        "n_cycles": n_cycles, "shape": shape, "coupling_length_m": coupling_length, "bending_share": share,
        "extended_contact": res.extended_contact, "floating": bool(n_hel == 2 and floating is not False),
        "units": {"ste_*_um": "um (transverse line of action)", "mesh_stiffness_*": "N/m (transverse)",
                  "peak_line_load": "N/m", "face_load": "N/m (per unit face width, transverse)",
                  "*_mm": "mm", "roll_angle_deg": "deg (pinion)", "torque": "N*m"},
    })
    return out, res, ref


def ste_figure(res, report):
    """Four panels: STE against the pinion roll angle (loaded/unloaded, pair and halves), its mesh harmonics,
    the contact pattern (peak line load over face × roll position), and the cycle-mean face load."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    ang = np.asarray(report["roll_angle_deg"])
    a = ax[0, 0]
    a.plot(ang, res.approach / UM, "k-", lw=1.8, label="loaded, pair")
    a.plot(ang, res.unloaded / UM, "k--", lw=1.2, label="unloaded, pair")
    if len(res.halves) == 2:
        for h, c in zip(res.halves, ("C0", "C3")):
            if np.ptp(res.half_approach[h] - res.approach) > 1e-9:
                a.plot(ang, res.half_approach[h] / UM, "-", color=c, lw=1, label=f"loaded, half {h}")
                a.plot(ang, res.unloaded_half[h] / UM, ":", color=c, lw=1, label=f"unloaded, half {h}")
    a.set_xlabel("pinion roll angle [deg]")
    a.set_ylabel("STE along the line of action [µm]")
    a.set_title(f"T1 = {res.torque:.4g} N·m: mean {report['ste_mean_um']:.2f} µm, p-p {report['ste_pp_um']:.2f} µm")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    a = ax[0, 1]
    n = len(report["ste_harmonics_um"])
    h = np.arange(1, n + 1)
    a.bar(h - 0.18, report["ste_harmonics_um"], 0.36, color="k", label="loaded")
    a.bar(h + 0.18, report["unloaded"]["ste_harmonics_um"], 0.36, color="0.6", label="unloaded")
    a.set_xlabel("mesh order")
    a.set_ylabel("STE amplitude [µm]")
    a.set_xticks(h)
    a.legend()
    a.set_title("harmonics of the pair STE")
    a.grid(alpha=0.3, axis="y")
    # contact pattern: peak line load at each (face, roll) cell over the cycle
    a = ax[1, 0]
    pts = res.points
    nh = len(res.halves)
    b = res.zeta[-1] - res.zeta[0] + res.slice_width
    zz = res.zeta[pts["slice"]] + (pts["half"] - 0.5 * (nh - 1)) * (b * 1.1)     # halves side by side
    q = pts["force"] / res.slice_width
    on = q > 0
    lo, hi = pts["u"][on].min(), pts["u"][on].max()
    pad = 0.05 * (hi - lo)
    ub = np.linspace(lo - pad, hi + pad, 81)
    zb = np.linspace(zz.min() - 0.5 * res.slice_width, zz.max() + 0.5 * res.slice_width, len(res.zeta) * nh + nh)
    grid = np.zeros((len(ub) - 1, len(zb) - 1))
    iu = np.clip(np.digitize(pts["u"][on], ub) - 1, 0, len(ub) - 2)
    iz = np.clip(np.digitize(zz[on], zb) - 1, 0, len(zb) - 2)
    np.maximum.at(grid, (iu, iz), q[on])
    grid[grid <= 0] = np.nan
    m = a.pcolormesh(zb / MM, ub, grid / 1e3, shading="flat", cmap="viridis")
    fig.colorbar(m, ax=a, label="peak line load [N/mm]")
    for u0 in (0.0, res.eps_alpha):
        a.axhline(u0, color="r", lw=0.8, ls="--")
    a.set_xlabel("face position, halves side by side [mm]")
    a.set_ylabel("roll position u [base pitches] (nominal path 0…ε_α)")
    a.set_title("contact pattern (pinion flank)")
    a = ax[1, 1]
    for hh, c in zip(res.halves, ("C0", "C3")):
        a.plot(res.zeta / MM, res.mean_face_load(hh) / 1e3, "o-", color=c, ms=3,
               label=f"half {hh}: K_Hβ = {res.k_h_beta(hh):.3f}")
    a.set_xlabel("axial position from the half centre ζ [mm]")
    a.set_ylabel("cycle-mean load per face width [N/mm]")
    a.set_ylim(bottom=0)
    a.set_title(f"face load (K_Hβ {report['k_h_beta']:.3f}, ISO closed form {report['k_h_beta_iso']:.3f}, "
                f"K_Hα {report['k_h_alpha']:.3f})", fontsize=9)
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def run(args) -> int:
    from gearbox_mbs.errors import check_int, check_real
    from gearbox_mbs.geometry.involute import pair_geometry
    from gearbox_mbs.geometry.loaded_contact import COUPLING_LENGTH_PER_MODULE
    from gearbox_mbs.io import check_output_paths, save_figure_atomic

    check_output_paths(**{"--plot": args.plot})
    torque = check_real("--torque", args.torque, 0.0, 1e9, lo_open=True, unit="N·m")
    n_slices = check_int("--slices", args.slices, 1, 400)
    n_pos = check_int("--positions", args.positions, 4, 4096)
    n_harm = check_int("--harmonics", args.harmonics, 1, 100)
    stagger = check_real("--stagger", args.stagger, -1.0, 1.0, unit="cycles")
    if args.coupling_length_mm is not None:
        lam = check_real("--coupling-length-mm", args.coupling_length_mm, 0.0, 1000.0, unit="mm") * MM
    share = None if args.bending_share is None else check_real("--bending-share", args.bending_share, 0.0, 1.0,
                                                                lo_open=True, hi_open=True)
    pair = _build_pair(args)
    geom = pair_geometry(pair)
    if args.coupling_length_mm is None:
        lam = COUPLING_LENGTH_PER_MODULE * geom.normal_module if args.coupled else 0.0
    halves = ("L", "R") if pair.is_herringbone else ("L",)
    mods, pitch_info = _modifications(args, geom, halves)
    if args.cycles is None:
        lcm = geom.z1 * geom.z2 // math.gcd(geom.z1, geom.z2)
        n_cyc = 1 if pitch_info is None else (lcm if lcm <= 400 else max(geom.z1, geom.z2))
    else:
        n_cyc = check_int("--cycles", args.cycles, 1, 100000)
    if n_cyc * n_pos > 200000:
        from gearbox_mbs.errors import ParameterError
        raise ParameterError("--cycles", n_cyc, f"× --positions {n_pos} must be at most 200000 mesh phases")
    out, res, _ = ste_report(pair, torque, mods, n_slices=n_slices, n_positions=n_pos, n_cycles=n_cyc,
                             stagger=stagger, shape=args.shape, coupling_length=lam, bending_share=share,
                             extended_contact=False if args.no_extended_contact else None,
                             floating=False if args.fixed_axial else None, n_harmonics=n_harm,
                             helix_mismatch=args.helix_mismatch_um * UM)
    out["pitch_deviations"] = pitch_info
    if args.plot:
        out["plot"] = str(save_figure_atomic(ste_figure(res, out), args.plot, dpi=110))
    if args.json:
        emit_json(out)
    else:
        print(f"STE loaded: mean {out['ste_mean_um']:.3f} µm, p-p {out['ste_pp_um']:.3f} µm; "
              f"harmonics {', '.join(f'{a:.3f}' for a in out['ste_harmonics_um'])} µm")
        print(f"STE unloaded: mean {out['unloaded']['ste_mean_um']:.3f} µm, p-p {out['unloaded']['ste_pp_um']:.3f} µm")
        print(f"K_Hβ {out['k_h_beta']:.4f} (ISO closed form {out['k_h_beta_iso']:.4f}), K_Hα {out['k_h_alpha']:.4f}; "
              f"contact u = {out['contact_window_base_pitches'][0]:.4f} … {out['contact_window_base_pitches'][1]:.4f} "
              f"(nominal 0 … {out['eps_alpha']:.4f})")
        if args.plot:
            print(f"plot: {out['plot']}")
    return 0
