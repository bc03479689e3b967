"""Numbers (and optional figures) of validation/slices_deviations_load_sharing.md for the seed 002/003 pair.

Run:  PYTHONPATH=. python validation/slices_deviations_load_sharing.py [--figures]
Computes on call of :func:`compute` (about a second); prints markdown tables; with ``--figures`` writes
validation/figures/slices_*.png.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.load_distribution import static_load_distribution
from gearbox_mbs.geometry.slices import herringbone_slices
from gearbox_mbs.io import save_figure_atomic
from gearbox_mbs.inputs.gears import GearPair, HerringboneGear

MN, BETA, FACE, GAP = 0.025, math.radians(26.0), 0.240, 0.250
T_OUT = 560e3                      # seed: output torque [N·m]
T1 = T_OUT * 25 / 32               # pinion torque [N·m]
TILT = math.radians(0.03)          # seed 003 axis tilt
ECC = 0.2e-3                       # seed 003 eccentricity [m]
CROWN = 0.02e-3                    # seed 003 lead crowning [m]
S = 20
PHI = np.arange(2000) / 2000


def seed_pair(face=FACE):
    p = HerringboneGear(25, MN, BETA, face, gap_width=GAP, hand_left=1)
    g = HerringboneGear(32, MN, BETA, face, gap_width=GAP, hand_left=-1)
    return GearPair(p, g)


def stiffness_table():
    pair = seed_pair()
    iso = iso6336_stiffness(pair, torque=T1)
    rows = []
    for shape in ("constant", "smooth"):
        for stagger in (0.0, 0.5):
            left, right = herringbone_slices(pair, S, stagger=stagger, shape=shape, torque=T1)
            kl, kr = left.total(PHI), right.total(PHI)
            kg = kl + kr
            m, a, b = left.fourier(4)
            mr, ar, br = right.fourier(4)
            amp_half = np.hypot(a, b)
            amp_gear = np.hypot(a + ar, b + br)
            rows.append(dict(shape=shape, stagger=stagger, k_half_mean=kl.mean(), k_half_p2p=np.ptp(kl),
                             k_gear_mean=kg.mean(), k_gear_p2p=np.ptp(kg), amp_half=amp_half, amp_gear=amp_gear,
                             eps_alpha=left.geometry.eps_alpha, eps_beta=left.eps_beta))
    return iso, rows


def sweep_eps_beta(shape, eps):
    out = []
    for eb in eps:
        pair = seed_pair(eb * math.pi * MN / math.sin(BETA))
        left, _ = herringbone_slices(pair, S, shape=shape)
        k = left.total(PHI)
        out.append(np.ptp(k) / k.mean())
    return np.array(out)


def load_cases():
    """Static load sharing for the seed's errors on the pinion's left half (gear held), S = 20 slices,
    phase-mean stiffness, output torque 560 kN·m."""
    pair = seed_pair()
    halves = herringbone_slices(pair, S, shape="smooth", torque=T1)
    crown = [HalfDeviation("gear", h, crowning=CROWN) for h in ("L", "R")]
    cases = {
        "perfect": [],
        "tilt 0.03° in plane (pinion L)": [HalfDeviation("pinion", "L", tilt_in_plane=TILT)],
        "tilt 0.03° out of plane (pinion L)": [HalfDeviation("pinion", "L", tilt_out_of_plane=TILT)],
        "eccentricity 0.2 mm (pinion L), worst angle": [HalfDeviation("pinion", "L", eccentricity=ECC,
                                                                     eccentricity_phase=math.pi / 2 - pair_alpha(pair))],
        "crowning 0.02 mm (both halves)": crown,
        "tilt in plane + crowning": [HalfDeviation("pinion", "L", tilt_in_plane=TILT)] + crown,
    }
    rows = []
    for name, devs in cases.items():
        for floating in (True, False):
            r = static_load_distribution(halves, T1, devs, floating=floating)
            rows.append(dict(case=name, floating=floating, share_L=r.share["L"], khb_L=r.peak_load_factor("L"),
                             khb_R=r.peak_load_factor("R"), approach=r.approach, axial_shift=r.axial_shift,
                             axial_force=r.axial_force, lifted=int((r.forces["L"] == 0).sum())))
    return rows


def pair_alpha(pair):
    return herringbone_slices(pair, 1)[0].geometry.alpha_wt


def eccentricity_over_revolution(n=72):
    """Share of L (held) and axial shift (floating) over one pinion revolution, eccentricity on pinion L."""
    pair = seed_pair()
    halves = herringbone_slices(pair, S, shape="smooth", torque=T1)
    dev = [HalfDeviation("pinion", "L", eccentricity=ECC)]
    th = 2 * np.pi * np.arange(n) / n
    share = np.array([static_load_distribution(halves, T1, dev, theta_pinion=t, floating=False).share["L"]
                      for t in th])
    shift = np.array([static_load_distribution(halves, T1, dev, theta_pinion=t, floating=True).axial_shift
                      for t in th])
    return th, share, shift


def compute():
    iso, rows = stiffness_table()
    eps = np.linspace(0.5, 3.5, 61)
    return dict(iso=iso, stiffness=rows, eps=eps, p2p_constant=sweep_eps_beta("constant", eps),
                p2p_smooth=sweep_eps_beta("smooth", eps), load=load_cases(), ecc=eccentricity_over_revolution())


def report(res) -> str:
    iso = res["iso"]
    st = res["stiffness"][0]
    out = [f"ISO 6336-1 at T1 = {T1 / 1e3:.1f} kN·m: c′ = {iso.c_prime:.3f}, c_γα = {iso.c_gamma_alpha:.3f} "
           f"N/(mm·µm), k_mean per half = {iso.k_mean / 1e9:.4f}e9 N/m; ε_α = {st['eps_alpha']:.4f}, "
           f"ε_β = {st['eps_beta']:.4f}", "",
           "| shape | stagger | half mean [N/µm] | half p2p [%] | gear mean [N/µm] | gear p2p [%] | "
           "half |k_h| h=1..4 [N/µm] | gear |k_h| h=1..4 [N/µm] |", "|---|---|---|---|---|---|---|---|"]
    for r in res["stiffness"]:
        out.append(f"| {r['shape']} | {r['stagger']} | {r['k_half_mean'] / 1e6:.1f} | "
                   f"{100 * r['k_half_p2p'] / r['k_half_mean']:.2f} | {r['k_gear_mean'] / 1e6:.1f} | "
                   f"{100 * r['k_gear_p2p'] / r['k_gear_mean']:.2f} | "
                   f"{', '.join(f'{v / 1e6:.1f}' for v in r['amp_half'])} | "
                   f"{', '.join(f'{v / 1e6:.1f}' for v in r['amp_gear'])} |")
    out += ["", "| case | axial float | share L | K_Hβ L | K_Hβ R | approach x [µm] | axial shift w [µm] | "
            "axial force [kN] | slices of L unloaded |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res["load"]:
        out.append(f"| {r['case']} | {'yes' if r['floating'] else 'no'} | {r['share_L']:.4f} | {r['khb_L']:.3f} | "
                   f"{r['khb_R']:.3f} | {r['approach'] * 1e6:.2f} | {r['axial_shift'] * 1e6:.2f} | "
                   f"{r['axial_force'] / 1e3:.1f} | {r['lifted']} |")
    th, share, shift = res["ecc"]
    out += ["", f"eccentricity 0.2 mm on pinion L over one revolution: held share L {share.min():.4f}…"
            f"{share.max():.4f}; floating axial shift {shift.min() * 1e6:.1f}…{shift.max() * 1e6:.1f} µm"]
    return "\n".join(out)


def figures(res, folder="validation/figures"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pair = seed_pair()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for stagger, ls in ((0.0, "-"), (0.5, "--")):
        left, right = herringbone_slices(pair, S, stagger=stagger, shape="smooth", torque=T1)
        ax[0].plot(PHI, (left.total(PHI) + right.total(PHI)) / 1e9, ls, label=f"gear, stagger {stagger}")
    ax[0].plot(PHI, left.total(PHI) / 1e9, ":", label="one half")
    ax[0].set(xlabel="mesh phase [cycles]", ylabel="mesh stiffness [GN/m]", title="seed 002 pair, smooth shape")
    ax[0].legend()
    ax[1].plot(res["eps"], 100 * res["p2p_constant"], label="constant")
    ax[1].plot(res["eps"], 100 * res["p2p_smooth"], label="smooth")
    ax[1].set(xlabel="overlap ratio ε_β", ylabel="peak-to-peak / mean of one half [%]", title="face-width sweep")
    ax[1].legend()
    fig.tight_layout()
    save_figure_atomic(fig, f"{folder}/slices_stiffness.png", dpi=110)
    return fig


if __name__ == "__main__":
    res = compute()
    print(report(res))
    if "--figures" in sys.argv:
        figures(res)
