"""Equivalent radiated power (ERP) of the housing's outer surface.

ERP is the sound power the surface would radiate if every element radiated as a piston in a rigid baffle
above its coincidence frequency (radiation efficiency 1)::

    P_ERP = ½ ρ c Σ_e A_e |v̂_n,e|²        (v̂_n: complex peak amplitude of the normal velocity)

(Fritze, Marburg & Hardtke, "Estimation of radiated sound power: a case study on common approximation
methods", Acta Acustica united with Acustica 95 (2009) 833–842, eq. (5); Cremer, Heckl & Petersson,
*Structure-Borne Sound*, 3rd ed., Springer 2005, §7.1) — an upper-bound figure, cheap, used to compare designs
and speeds rather than as an absolute sound power. Air at 20 °C: ρ = 1.204 kg/m³, c = 343.2 m/s.

The outer surface: the boundary triangles of the tet mesh whose outward normal ray from the centroid leaves the
housing without crossing the mesh again (so the cavity walls and the bearing bores, which face the inside,
are left out); v_n,e = n_e · (mean of its three corner velocities). Regions: the triangles grouped by the
dominant axis of their outward normal (+x, −x: sides; +y: top; −y: bottom; ±z: end walls).
"""

from __future__ import annotations

import numpy as np

RHO_AIR = 1.204     # [kg/m³] dry air at 20 °C, 1 atm
C_AIR = 343.2       # [m/s]


def exposed_triangles(points: np.ndarray, tri: np.ndarray, chunk: int = 256) -> np.ndarray:
    """(nf,) True for the triangles whose outward normal ray from the centroid hits no other triangle
    (Möller–Trumbore, all pairs in chunks)."""
    P = np.asarray(points, float)
    T = np.asarray(tri, int)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    e1, e2 = b - a, c - a
    nrm = np.cross(e1, e2)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    cen = (a + b + c) / 3.0
    size = float(np.ptp(P, axis=0).max())
    eps = 1e-9 * size
    out = np.ones(len(T), bool)
    for s in range(0, len(T), chunk):
        o = cen[s:s + chunk] + eps * nrm[s:s + chunk]            # (r, 3)
        d = nrm[s:s + chunk]
        pv = np.cross(d[:, None, :], e2[None, :, :])             # (r, nf, 3)
        det = np.einsum("fk,rfk->rf", e1, pv)
        ok = np.abs(det) > 1e-14 * size * size
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = o[:, None, :] - a[None, :, :]
        u = np.einsum("rfk,rfk->rf", tv, pv) * inv
        qv = np.cross(tv, e1[None, :, :])
        v = np.einsum("rk,rfk->rf", d, qv) * inv
        t = np.einsum("fk,rfk->rf", e2, qv) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > eps)
        hit[np.arange(len(o)), np.arange(s, s + len(o))] = False
        out[s:s + chunk] = ~hit.any(axis=1)
    return out


class SurfaceRadiation:
    """ERP of a surface whose displacements are ``basis @ q`` (3 per node).

    Parameters
    ----------
    points : (n, 3) [m]; tri : (nf, 3) outward-oriented triangles; basis : (3n, m) nodal displacement per unit
    coordinate [m]; outer : (nf,) bool, triangles that radiate (default: :func:`exposed_triangles`)
    """

    def __init__(self, points, tri, basis, outer=None):
        P = np.asarray(points, float)
        T = np.asarray(tri, int)
        keep = exposed_triangles(P, T) if outer is None else np.asarray(outer, bool)
        T = T[keep]
        self.tri = T
        cr = np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]])
        self.areas = 0.5 * np.linalg.norm(cr, axis=1)
        self.normals = cr / (2 * self.areas[:, None])
        Psi = np.asarray(basis, float).reshape(len(P), 3, -1)
        self.normal_op = np.einsum("tk,tkm->tm", self.normals, Psi[T].mean(axis=1))     # (nt, m)
        axis = np.argmax(np.abs(self.normals), axis=1)
        sgn = np.where(self.normals[np.arange(len(T)), axis] >= 0, "+", "-")
        self.regions = np.array([f"{s}{'xyz'[a]}" for s, a in zip(sgn, axis)])
        self.points = P

    @classmethod
    def of_housing(cls, housing):
        """The outer surface of a :class:`~gearbox_mbs.fem.craig_bampton.ReducedHousing` (Craig–Bampton
        coordinates in, ``exudyn.FEM`` sign convention), computed once per housing object."""
        key = "_surface_radiation"
        cached = housing.extra.get(key) if isinstance(housing.extra, dict) else None
        if cached is None:
            cached = cls(housing.points, housing.surface, housing.mode_basis)
            if isinstance(housing.extra, dict):
                housing.extra[key] = cached
        return cached

    def power(self, q, nu: float, rho: float = RHO_AIR, c: float = C_AIR) -> np.ndarray:
        """(nt,) ERP of each triangle [W] for complex peak coordinates ``q`` at angular frequency ``nu`` [rad/s]."""
        vn = 1j * nu * (self.normal_op @ np.asarray(q))
        return 0.5 * rho * c * self.areas * np.abs(vn) ** 2

    def power_forms(self) -> dict:
        """Region → Hermitian form A [W·s²/m²] with ERP = ν² qᴴ A q in air (:data:`RHO_AIR`, :data:`C_AIR`) for
        complex peak coordinates q at ν [rad/s]: the sum of :meth:`power` over the region's triangles
        (``"total"``: all), computed once."""
        forms = getattr(self, "_forms", None)
        if forms is None:
            def form(sel):
                N = self.normal_op[sel]
                return 0.5 * RHO_AIR * C_AIR * (N.T * self.areas[sel]) @ N
            forms = {str(r): form(self.regions == r) for r in np.unique(self.regions)}
            forms["total"] = sum(forms.values())
            self._forms = forms
        return forms

    def region_power(self, p_tri: np.ndarray) -> dict:
        """ERP [W] summed per region (+x, −x, +y, −y, +z, −z)."""
        return {str(r): float(p_tri[self.regions == r].sum()) for r in np.unique(self.regions)}

    def figure(self, p_tri: np.ndarray, title: str = ""):
        """Outer surface coloured by ERP per unit area [dB re its maximum] (x, z horizontal; y up)."""
        import matplotlib.pyplot as plt
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        dens = p_tri / self.areas
        db = 10 * np.log10(np.maximum(dens, 1e-300) / max(float(dens.max()), 1e-300))
        cmap = plt.get_cmap("inferno")
        col = cmap(np.clip((db + 40) / 40, 0, 1))
        fig = plt.figure(figsize=(7.5, 5.5))
        ax = fig.add_subplot(projection="3d")
        ax.add_collection3d(Poly3DCollection(self.points[self.tri][:, :, [0, 2, 1]], facecolors=col, edgecolors="none"))
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[2], hi[2]); ax.set_zlim(lo[1], hi[1])
        ax.set_box_aspect((hi[0] - lo[0], hi[2] - lo[2], hi[1] - lo[1]))
        ax.set_xlabel("x [m]"); ax.set_ylabel("z [m]"); ax.set_zlabel("y [m]")
        ax.view_init(elev=25, azim=-55)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(-40, 0))
        fig.colorbar(sm, ax=ax, shrink=0.6, label="ERP per area [dB re max]")
        ax.set_title(title)
        return fig
