"""Numbers and figures of ``validation/ste.md``: loaded tooth contact and static transmission error.

Run from the repository root: ``python validation/ste_report.py [--figures]`` (about a minute).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from gearbox_mbs.catalog.gearboxes.seed002_gears import gear_pair  # noqa: E402
from gearbox_mbs.geometry.corner_contact import corner_contact  # noqa: E402
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness  # noqa: E402
from gearbox_mbs.geometry.loaded_contact import loaded_contact  # noqa: E402
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices  # noqa: E402
from gearbox_mbs.geometry.tooth_modifications import FlankModification, symmetric_modifications  # noqa: E402
from gearbox_mbs.inputs.gears import GearPair, HelicalGear  # noqa: E402

T1 = 560e3 * 25 / 32
UM = 1e-6
FIG = ROOT / "validation" / "figures"


def iso_khb(r):
    return 1 + r / 2 if r <= 2 else math.sqrt(2 * r)


def mismatch(f):
    return [FlankModification("pinion", "L", helix_slope=f), FlankModification("pinion", "R", helix_slope=-f)]


def corner(pair):
    sl = herringbone_slices(pair, 20, shape="constant", torque=T1)
    g = sl[0].geometry
    print("## corner gap")
    for sign, u0, name in ((-1, 0.0, "A (gear tip on pinion flank)"), (1, g.eps_alpha, "E (pinion tip on gear flank)")):
        du = np.array([0.002, 0.01, 0.05, 0.1])
        gap = corner_contact(g, u0 + sign * du)["gap"]
        coef = gap / (du * g.p_bt) ** 2
        print(f"{name}: g/Δs² = {', '.join(f'{c:.3f}' for c in coef)} 1/m at Δu = {du} → ρ_eff = {1 / (2 * coef[0]) * 1e3:.1f} mm")
    return g


def perfect(pair):
    print("## perfect pair (constant shape unless noted)")
    rows = []
    for shape in ("constant", "smooth"):
        for stagger in (0.0, 0.5):
            sl = herringbone_slices(pair, 40, stagger=stagger, shape=shape, torque=T1)
            g = sl[0].geometry
            kbar = 2 * sl[0].k_mean * math.cos(g.beta_b) ** 2
            f = T1 / g.rb1
            for ext in (False, True):
                r = loaded_contact(sl, T1, n_positions=128, extended_contact=ext)
                lo, hi = r.contact_window
                rows.append((shape, stagger, ext, r.ste_mean / UM, f / kbar / UM, r.ste_peak_to_peak / UM,
                             r.harmonics(n=2)[0] / UM, lo, hi - g.eps_alpha, r.k_h_beta()))
    print("| shape | stagger | corner contact | STE mean [µm] | F/K̄ [µm] | STE p-p [µm] | 1×GMF [µm] | window start [pitches] | beyond E [pitches] | K_Hβ |")
    for row in rows:
        print("| {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.4f} | {:.4f} | {:.4f} |".format(*row))


def design_load(pair, figures):
    print("## design load")
    spur = GearPair(HelicalGear(25, 0.005, 0.0, face_width=0.05), HelicalGear(32, 0.005, 0.0, face_width=0.05))
    sl = HelixSlices.from_pair(spur, 10, shape="constant")
    g = sl.geometry
    kp = sl.k_single * sl.n_slices
    c = 20e-6
    fd = kp * c
    ratios = np.linspace(0.1, 2.5, 25)
    mods = symmetric_modifications(halves=("L",), tip_relief=c)
    pp = {e: [loaded_contact(sl, r * fd * g.rb1, mods, n_positions=200, extended_contact=e).ste_peak_to_peak
              for r in ratios] for e in (False, True)}
    ref = np.abs(ratios - 1) * fd / (2 * kp)
    print(f"spur 25/32 m 5 mm b 50 mm, ε_α = {g.eps_alpha:.4f}, k_p = {kp:.4g} N/m, C = 20 µm: F_d = {fd:.1f} N "
          f"(T_d = {fd * g.rb1:.1f} N·m); max |p-p − closed form| = {np.abs(np.array(pp[False]) - ref).max():.2e} m "
          f"(no corner contact); with corner contact {np.abs(np.array(pp[True]) - ref).max():.2e} m")
    # helical seed pair: p-p against torque for three long-relief amounts
    slh = herringbone_slices(pair, 40, shape="constant", torque=T1)
    gh = slh[0].geometry
    cprime = iso6336_stiffness(pair, torque=T1).c_prime * 1e9          # N/m² (ISO single stiffness c′)
    c_p = slh[0].peak_single_pair_stiffness_per_width * math.cos(gh.beta_b) ** 2   # the model's, transverse
    print(f"single-pair stiffness per width: model plateau c_p = {c_p / 1e9:.3f}, ISO c′ = {cprime / 1e9:.3f} N/(mm·µm)")
    t_frac = np.linspace(0.05, 1.6, 32)
    hel = {}
    for ca in (50e-6, 100e-6, 150e-6):
        m = symmetric_modifications(tip_relief=ca)
        hel[ca] = np.array([loaded_contact(slh, t * T1, m, n_positions=64).ste_peak_to_peak for t in t_frac])
        t_rule = ca * cprime * 2 * gh.face_width * gh.rb1 / T1        # single-pair deflection F_bt/(b c′) = C_a
        t_model = ca * c_p * 2 * gh.face_width * gh.rb1 / T1
        i = int(np.argmin(hel[ca]))
        at = loaded_contact(slh, t_model * T1, m, n_positions=64).ste_peak_to_peak
        print(f"seed pair, long linear tip relief {ca / UM:.0f} µm on both gears: smallest sampled p-p {hel[ca][i] / UM:.2f} µm "
              f"at T = {t_frac[i]:.2f} T1; F_bt/(b c_p) = C_a at {t_model:.3f} T1 (p-p there {at / UM:.3f} µm), "
              f"F_bt/(b c′) = C_a at {t_rule:.3f} T1; unmodified p-p at T1 "
              f"{loaded_contact(slh, T1, n_positions=64).ste_peak_to_peak / UM:.2f} µm")
    if figures:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
        a = ax[0]
        a.plot(ratios, ref / UM, "k-", lw=2, label="closed form |F − F_d| / (2 k_p)")
        a.plot(ratios, np.array(pp[False]) / UM, "o", color="C0", ms=5, label="model, contact on [0, ε_α]")
        a.plot(ratios, np.array(pp[True]) / UM, "x", color="C3", ms=6, label="model, with corner contact")
        a.set_xlabel("load F / F_d (F_d = k_p C)")
        a.set_ylabel("STE peak-to-peak [µm]")
        a.set_title("spur 25/32, long linear tip relief C = 20 µm on both gears")
        a.legend()
        a.grid(alpha=0.3)
        a = ax[1]
        for ca, col in zip(hel, ("C0", "C1", "C2")):
            a.plot(t_frac, hel[ca] / UM, "-", color=col, label=f"C_a = {ca / UM:.0f} µm")
            a.axvline(ca * c_p * 2 * gh.face_width * gh.rb1 / T1, color=col, ls=":", lw=1)
        m0 = np.array([loaded_contact(slh, t * T1, n_positions=64).ste_peak_to_peak for t in t_frac])
        a.plot(t_frac, m0 / UM, "k--", label="unmodified")
        a.set_xlabel("pinion torque / 437.5 kN·m")
        a.set_ylabel("STE peak-to-peak [µm]")
        a.set_title("seed 002 herringbone pair, long linear tip relief (dotted: F_bt/(b c_p) = C_a)", fontsize=9)
        a.legend()
        a.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(FIG / "ste_design_load.png", dpi=110)
        plt.close(fig)


def khb(pair, figures):
    print("## K_Hβ against ISO 6336-1")
    iso = iso6336_stiffness(pair, torque=T1)
    c = iso.c_gamma_alpha * 1e9
    sl = herringbone_slices(pair, 80, shape="constant", torque=T1)
    g = sl[0].geometry
    w_m = T1 / g.rb1 / 2 / g.face_width
    fs = np.array([25, 50, 100, 150, 200, 250, 300, 400, 600, 800]) * UM
    model = []
    for f in fs:
        r = loaded_contact(sl, T1, mismatch(f), n_positions=32, extended_contact=False)
        model.append(r.k_h_beta())
    x = fs * c / w_m
    ref = np.array([iso_khb(v) for v in x])
    print("| F_βy [µm] | F_βy c_γα / (F_bt/b) | closed form | model (80 slices, cycle mean) | rel. diff |")
    for f, xx, rr, mm in zip(fs, x, ref, model):
        print(f"| {f / UM:.0f} | {xx:.3f} | {rr:.4f} | {mm:.4f} | {mm / rr - 1:+.2%} |")
    if figures:
        import matplotlib.pyplot as plt
        fig, a = plt.subplots(figsize=(6.5, 4.5))
        xs = np.linspace(0, x.max() * 1.05, 200)
        a.plot(xs, [iso_khb(v) for v in xs], "k-", label="ISO 6336-1 closed form (c = c_γα, F_bt/b)")
        a.plot(x, model, "o", color="C3", label="loaded contact, seed pair, 80 slices")
        a.axvline(2.0, color="0.5", ls=":", lw=1)
        a.text(2.05, 1.2, "partial contact →", color="0.4")
        a.set_xlabel("F_βy c / (F/b)")
        a.set_ylabel("K_Hβ")
        a.legend()
        a.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(FIG / "ste_k_h_beta.png", dpi=110)
        plt.close(fig)


def convergence(pair):
    print("## slice-count convergence (tip relief 80 µm, lead crowning 30 µm, F_βy ±60 µm; corner contact on)")
    mods = symmetric_modifications(tip_relief=80e-6, lead_crowning=30e-6) + mismatch(60e-6)
    print("| slices per helix | coupling | STE mean [µm] | STE p-p [µm] | 1×GMF [µm] | K_Hβ | contact window [pitches] |")
    for lam in (0.0, 1.9 * 0.025):
        for s in (10, 20, 40, 80, 160):
            r = loaded_contact(herringbone_slices(pair, s, shape="constant", torque=T1), T1, mods, n_positions=48,
                               coupling_length=lam)
            lo, hi = r.contact_window
            print(f"| {s} | {'λ = 1.9 m_n' if lam else 'none'} | {r.ste_mean / UM:.3f} | {r.ste_peak_to_peak / UM:.3f} | "
                  f"{r.harmonics(n=1)[0] / UM:.3f} | {r.k_h_beta():.4f} | {lo:.4f} … {hi:.4f} |")


def coupling(pair):
    print("## slice coupling (bending share 0.5)")
    print("| case | λ [mm] | STE mean [µm] | STE p-p [µm] | K_Hβ | loaded slices of 40 |")
    sl = herringbone_slices(pair, 40, shape="constant", torque=T1)
    for name, mods in (("F_βy 100 µm (full contact)", mismatch(100e-6)), ("F_βy 400 µm (partial)", mismatch(400e-6)),
                       ("lead crowning 400 µm", symmetric_modifications(lead_crowning=400e-6))):
        for lam in (0.0, 0.0125, 0.025, 1.9 * 0.025):
            r = loaded_contact(sl, T1, mods, n_positions=32, coupling_length=lam)
            w = r.mean_face_load("L")
            print(f"| {name} | {lam * 1e3:.1f} | {r.ste_mean / UM:.2f} | {r.ste_peak_to_peak / UM:.2f} | "
                  f"{r.k_h_beta():.4f} | {(w > 1e-3 * w.max()).sum()} |")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--figures", action="store_true", help="write validation/figures/ste_*.png")
    args = p.parse_args(argv)
    pair = gear_pair()
    corner(pair)
    perfect(pair)
    design_load(pair, args.figures)
    khb(pair, args.figures)
    convergence(pair)
    coupling(pair)
    if args.figures:
        from gearbox_mbs.cli import main as cli
        cli(["ste", "--z1", "25", "--z2", "32", "--mn", "0.025", "--beta-deg", "26", "--face-width", "0.24",
             "--torque", str(T1), "--tip-relief-um", "100", "--lead-crowning-um", "20", "--helix-mismatch-um", "100",
             "--plot", str(FIG / "ste_seed002.png")])
        cli(["ste", "--z1", "25", "--z2", "32", "--mn", "0.025", "--beta-deg", "26", "--face-width", "0.24",
             "--torque", str(T1), "--tip-relief-um", "100", "--lead-crowning-um", "20", "--helix-mismatch-um", "100",
             "--coupled", "--slices", "80", "--plot", str(FIG / "ste_seed002_coupled.png")])


if __name__ == "__main__":
    main()
