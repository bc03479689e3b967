"""3-D FE of a rack tooth on its rim: how a tooth couples neighbouring slices along the face, and the coupling
length λ and bending share φ_b of the slice coupling in ``gearbox_mbs/geometry/loaded_contact.py``.

Quadratic tetrahedra (``gearbox_mbs/fem/tet_fe.py``), steel; ISO 53 A rack tooth (no fillet) of module
m_n = 1 on a rim block of its root width and 1.5 m_n depth, clamped at the bottom; face width 12 m_n.
Loads along the flank line at the reference line (1.25 m_n above the root), normal to the flank:
a uniform line load (→ c, the stiffness per unit face width), a point load at mid-face (→ the spread of
the deflection along the face) and a linear line load 0 … 2 q (→ the end effect of a slope). The
two-layer Pasternak model (local spring in series with a shear-coupled bending layer, free ends) gives,
continuous: point load w_b = φ P/(2 c λ) e^(−|ζ|/λ); linear load c w/q = 1 − φ (λ/L) sinh(x/λ)/(q cosh(L/λ)).
Run from the repository root: ``python validation/ste_tooth_fe.py`` (≈ 20 s).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from gearbox_mbs.fem.tet_fe import stiffness_mass, to_quadratic  # noqa: E402
from gearbox_mbs.inputs.material import Material

ALPHA = math.radians(20.0)
B = 12.0           # face width [m_n]
Y_LOAD = 1.25      # load line above the root [m_n]


def rack_tooth_mesh(nx=3, ny_tooth=9, ny_rim=3, nz=48, rim=1.5):
    """Structured tet4 mesh (Kuhn split of hexahedra) of the tooth and its rim, m_n = 1 m."""
    s_root = 0.5 * math.pi + 2 * 1.25 * math.tan(ALPHA)
    ys = np.r_[np.linspace(-rim, 0.0, ny_rim + 1)[:-1], np.linspace(0.0, 2.25, ny_tooth + 1)]
    X, Y, Z = np.meshgrid(np.linspace(-0.5, 0.5, nx + 1), ys, np.linspace(0.0, B, nz + 1), indexing="ij")
    width = np.where(Y < 0, s_root, s_root - 2 * Y * math.tan(ALPHA))
    pts = np.stack([X * width, Y, Z], -1).reshape(-1, 3)
    idx = np.arange(len(pts)).reshape(X.shape)
    tets = []
    for i in range(nx):
        for j in range(len(ys) - 1):
            for k in range(nz):
                for order in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
                    v, path = [0, 0, 0], [idx[i, j, k]]
                    for ax in order:
                        v[ax] = 1
                        path.append(idx[i + v[0], j + v[1], k + v[2]])
                    tets.append(path)
    tets = np.array(tets)
    p = pts[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    tets[vol < 0] = tets[vol < 0][:, [0, 2, 1, 3]]
    return pts, tets, s_root


def solve_cases():
    """Deflections (normal to the flank) along the load line for the three load cases, and c [N/m²]."""
    pts, tets, s_root = rack_tooth_mesh()
    p10, t10 = to_quadratic(pts, tets)
    K, _ = stiffness_mass(p10, t10, Material(206e9, 0.3, 7850.0))
    half = 0.5 * (s_root - 2 * Y_LOAD * math.tan(ALPHA))
    row = np.nonzero((np.abs(p10[:, 1] - Y_LOAD) < 1e-9) & (np.abs(p10[:, 0] - half) < 1e-9))[0]
    row = row[np.argsort(p10[row, 2])]
    z = p10[row, 2]
    n = np.array([math.cos(ALPHA), math.sin(ALPHA), 0.0])      # outward flank normal
    clamped = np.nonzero(np.abs(p10[:, 1] - p10[:, 1].min()) < 1e-9)[0]
    free = np.setdiff1d(np.arange(3 * len(p10)), (3 * clamped[:, None] + np.arange(3)).ravel())
    lu = spla.splu(K[free][:, free].tocsc())

    def deflection(weights):
        f = np.zeros(3 * len(p10))
        for node, w in zip(row, weights):
            f[3 * node:3 * node + 3] -= w * n
        u = np.zeros_like(f)
        u[free] = lu.solve(f[free])
        return -(u.reshape(-1, 3)[row] @ n)

    simpson = np.zeros(len(z))                    # consistent line-load weights of quadratic edges
    for e in range(0, len(z) - 1, 2):
        h = z[e + 2] - z[e]
        simpson[e:e + 3] += (h / 6, 4 * h / 6, h / 6)
    mid = len(z) // 2
    zeta = z - z[mid]
    w_u = deflection(simpson)
    point = np.zeros(len(z))
    point[mid] = 1.0
    w_p = deflection(point)
    q_lin = 1.0 + zeta / zeta.max()
    w_l = deflection(simpson * q_lin)
    return zeta, w_u, w_p, w_l, q_lin, 1.0 / w_u[mid], len(p10)


def main():
    zeta, w_u, w_p, w_l, q_lin, c, nodes = solve_cases()
    L = zeta.max()
    print(f"tet10 nodes {nodes}; uniform line load: c = {c / 1e9:.2f} N/(mm·µm) per tooth (bending, shear, rim; "
          f"scale-free), end/mid deflection {w_u[0] / w_u[len(w_u) // 2]:.4f}")
    tail = (np.abs(zeta) >= 1.0) & (np.abs(zeta) <= 4.0)

    def residuals(p, which):
        lam, phi = p
        r = []
        if "tail" in which:
            r.append((phi / (2 * c * lam) * np.exp(-np.abs(zeta[tail]) / lam) - w_p[tail]) / w_p[tail])
        if "linear" in which:   # c w against the FE over the whole face, relative to the peak load 2 q
            cw = q_lin - phi * (lam / L) * np.sinh(zeta / lam) / np.cosh(L / lam)
            r.append(0.5 * (cw - c * w_l))
        return np.concatenate(r)

    print("| fit to | λ [m_n] | φ_b | rms rel. error point-load tail | rms error c w / 2q linear load | c w/q at the heavy end (FE {:.4f}) |"
          .format(c * w_l[-1] / q_lin[-1]))
    for which in (("tail",), ("linear",), ("tail", "linear")):
        fit = least_squares(residuals, [1.5, 0.87], args=(which,), bounds=([0.1, 0.05], [10.0, 0.999]))
        lam, phi = fit.x
        rt = residuals(fit.x, ("tail",))
        rl = residuals(fit.x, ("linear",))
        end = 1 - phi * (lam / (2 * L)) * math.tanh(L / lam)
        print(f"| {' + '.join(which)} | {lam:.2f} | {phi:.3f} | {np.sqrt(np.mean(rt ** 2)):.3f} | "
              f"{np.sqrt(np.mean(rl ** 2)):.4f} | {end:.4f} |")
    print("linear load, c w/q along the face (FE):",
          ", ".join(f"{f:.2f}: {c * w_l[i] / q_lin[i]:.4f}" for f, i in
                    ((f, int(round(f * (len(zeta) - 1)))) for f in (0.1, 0.25, 0.5, 0.75, 0.9, 1.0))))


if __name__ == "__main__":
    main()
