"""Seed 004 random excitation: state-space basins with one truncated-normal draw per mesh cycle of damping,
power, speed or backlash (the seed's cases), fractions with 95 % intervals over realisations.

Two classifications are reported for every case: the seed's tolerance rule (periodic if Poincaré points repeat
within ``tol``; else "chaotic") and the largest Lyapunov exponent of the random system (the shadow trajectory
sees the same draws): non-periodic cells with λ1 ≤ 0.01 per period are "quasi" (a noisy but stable attractor).

Compute: ``run(grid, n_realisations, ...)`` (importable). Run as a script to print the table.
"""

from __future__ import annotations

from dataclasses import replace

from gearbox_mbs.reduced.cell_mapping import MapSpec, compute_map, random_basin_fractions
from gearbox_mbs.reduced.random_excitation import SEED_CASES, centred_case
from gearbox_mbs.catalog.gearboxes.seed004_star import parameters

#: operating points: the seed's reference (9000 r/min; power 3000 kW, 3200 kW for the power case) and a
#: deterministic period-1 point of our model (7500 r/min, 3000 kW)
POINTS = {"ref9000": (9000.0, 3.0e6), "P1-7500": (7500.0, 3.0e6)}


def cases_at(speed_rpm: float, power: float) -> dict:
    """The seed's random cases, speed and power centred on the operating point (σ = 3 r/min, 3 kW)."""
    pw = 3.2e6 if speed_rpm == 9000.0 else power       # the seed centres random power on 3200 kW
    return {name: centred_case(name, speed_rpm, pw) for name in SEED_CASES}


def run(grid: int = 60, n_realisations: int = 3, n_periods: int = 300, tol: float = 1e-3, points=None,
        method: str = "normal") -> dict:
    """Random basin fractions → {point: {"deterministic": fractions, case: {...}}}.

    Parameters
    ----------
    grid : cells per axis [-]; n_realisations : R [-]; n_periods : periods per cell [-]
    tol : period tolerance [-] (dimensionless state; 1e-3 = 0.1 µm, above the noise-free round-off)
    points : subset of :data:`POINTS`; method : truncated-normal method
    """
    p = parameters()
    out = {}
    for pname in points or POINTS:
        speed, power = POINTS[pname]
        res = {}
        for name, rs in cases_at(speed, power).items():
            pw = rs.mean if rs.parameter == "power" else power
            spec = MapSpec(plane="state", grid=grid, speed_rpm=speed, power=pw, n_periods=n_periods, tol=tol,
                           lyapunov=True)
            res[name] = random_basin_fractions(p, spec, replace(rs, method=method), n_realisations)
        det = compute_map(p, MapSpec(plane="state", grid=grid, speed_rpm=speed, power=power, n_periods=n_periods,
                                     tol=tol, lyapunov=True), quiet=True)
        res["deterministic"] = det.fractions
        out[pname] = res
    return out


if __name__ == "__main__":
    import json
    import sys
    from pathlib import Path
    grid = int(sys.argv[1]) if len(sys.argv) > 1 else 60
    R = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    res = run(grid, R)
    for pt, cases in res.items():
        print(pt, "deterministic", {k: round(100 * v, 1) for k, v in cases["deterministic"].items() if v})
        for k, r in cases.items():
            if k == "deterministic":
                continue
            print("  ", k, {c: f"{100 * r['mean'][c]:.1f} ± {100 * r['ci95'][c]:.1f} %" for c in r["classes"]
                           if r["mean"][c] > 0})
    Path("out/seed004").mkdir(parents=True, exist_ok=True)
    Path(f"out/seed004/random_{grid}_R{R}.json").write_text(json.dumps(res, indent=1, default=str))
