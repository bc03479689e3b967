"""Parametric single-stage gearbox housing (gmsh OpenCASCADE) → linear tetrahedral mesh, length unit m.

The housing of the seed 002/003 gearbox, simplified the way the seed describes it (no chamfers, no oil
holes): a closed hollow box around the herringbone pair, two end walls carrying four bearing bosses
(sleeves) whose bores are the bearing seats, and a mounting base plate under the box.

Global frame (shared with the Exudyn model): z = shaft axis, input (pinion) axis at x = y = 0, output
(gear) axis at x = a, y = 0, gear mid-plane z = 0, y up, base plate underneath (y < 0).

Physical groups written to the ``.msh`` file (names used by :mod:`gearbox_mbs.fem.mesh`):
``housing`` (volume), ``seat-input-fixed``, ``seat-input-floating``, ``seat-output-a``,
``seat-output-b`` (the cylindrical bore surfaces) and ``base`` (bottom face of the base plate).

Levels: ``coarse`` (committed with the package, :data:`MESH_DIR`, listed with its sha256 in
``registry.json``) and ``full`` (generated on first use into the cache, :func:`gearbox_mbs.fem.housing.mesh_file`).
Regenerate the committed mesh from a checkout with ``python meshes/housing_gmsh.py coarse --commit``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from gearbox_mbs.fem.mesh import BASE_NAME, SEAT_NAMES
from gearbox_mbs.io import save_bytes_atomic

#: package data folder of the committed mesh(es) and their registry
MESH_DIR = Path(__file__).resolve().parents[1] / "catalog" / "meshes"
#: characteristic element length per level [m] (tuned: coarse ≤ 2,000 nodes, full ≥ 9,351 nodes)
LEVEL_SIZE_M = {"coarse": 0.165, "full": 0.062}
COMMITTED = {"coarse": "housing_coarse.msh"}


def _check(field, value, lo, hi):
    v = float(value)
    if not (math.isfinite(v) and lo < v < hi):
        raise ValueError(f"{field} = {value!r} is invalid: must be in ({lo:g}, {hi:g}) m")
    return v


@dataclass(frozen=True)
class HousingGeometry:
    """Dimensions of the parametric housing [m]. Defaults: the seed 002/003 gearbox.

    Parameters
    ----------
    center_distance : shaft centre distance a [m] (m_n (z1+z2) / (2 cos β) = 0.79270 m)
    seat_z : axial position of the bearing seats, ±seat_z [m]
    bore_input, bore_output : seat bore diameters = bearing outer diameters [m]
    seat_width_input, seat_width_output : bearing (seat) widths [m]
    tip_input, tip_output : gear tip diameters the cavity must clear [m]
    face_half_width : half the total herringbone face width (240 + 250 + 240 mm)/2 [m]
    clearance : radial/axial clearance between gear tips and inner wall [m]
    wall : wall thickness of box and end walls [m]
    boss_wall : radial wall thickness of the bearing bosses [m]
    base_thickness, base_overhang : base plate thickness and its overhang beyond the box [m]
    """

    center_distance: float = 0.79270
    seat_z: float = 0.65
    bore_input: float = 0.58
    bore_output: float = 0.62
    seat_width_input: float = 0.19
    seat_width_output: float = 0.20
    tip_input: float = 0.745
    tip_output: float = 0.94
    face_half_width: float = 0.365
    clearance: float = 0.05
    wall: float = 0.05
    boss_wall: float = 0.08
    base_thickness: float = 0.06
    base_overhang: float = 0.10

    def __post_init__(self):
        for name, val in asdict(self).items():
            _check(name, val, 0.0, 10.0)
        r_in = self.bore_input / 2 + self.boss_wall
        r_out = self.bore_output / 2 + self.boss_wall
        if r_in + r_out >= self.center_distance:
            raise ValueError(f"boss_wall = {self.boss_wall!r} is invalid: bosses overlap "
                             f"(outer radii {r_in:.3f} + {r_out:.3f} m ≥ centre distance {self.center_distance} m)")
        if self.seat_z - max(self.seat_width_input, self.seat_width_output) / 2 <= self.face_half_width:
            raise ValueError(f"seat_z = {self.seat_z!r} is invalid: the seats overlap the gear faces "
                             f"(face half width {self.face_half_width} m)")

    # derived extents ---------------------------------------------------------------------------------
    def cavity(self):
        """Inner cavity box (x0, y0, z0, x1, y1, z1) [m]."""
        c = self.clearance
        rt1, rt2 = self.tip_input / 2, self.tip_output / 2
        zc = self.seat_z + max(self.seat_width_input, self.seat_width_output) / 2 - self.wall
        return (-rt1 - c, -rt2 - c, -zc, self.center_distance + rt2 + c, rt2 + c, zc)

    def seats(self):
        """name → (x, y, z, radius, width) of each seat [m]."""
        a, zs = self.center_distance, self.seat_z
        ri, ro = self.bore_input / 2, self.bore_output / 2
        wi, wo = self.seat_width_input, self.seat_width_output
        return {"seat-input-fixed": (0.0, 0.0, -zs, ri, wi), "seat-input-floating": (0.0, 0.0, zs, ri, wi),
                "seat-output-a": (a, 0.0, -zs, ro, wo), "seat-output-b": (a, 0.0, zs, ro, wo)}


def build(level_or_size, out, geometry: HousingGeometry | None = None, verbose=False) -> dict:
    """Mesh the housing with gmsh and write a ``.msh`` (format 4.1) file.

    Parameters
    ----------
    level_or_size : ``"coarse"``, ``"full"`` or a characteristic element length [m]
    out : output ``.msh`` file, written atomically (a temporary file beside it, then renamed)
    geometry : housing dimensions (default: the seed 002/003 gearbox)

    Returns
    -------
    dict with ``file``, ``n_nodes``, ``n_tets``, ``size_m``, ``geometry``.
    """
    import gmsh

    g = geometry or HousingGeometry()
    if isinstance(level_or_size, str):
        if level_or_size not in LEVEL_SIZE_M:
            raise ValueError(f"level = {level_or_size!r} is invalid: must be one of {sorted(LEVEL_SIZE_M)}")
        h = LEVEL_SIZE_M[level_or_size]
    else:
        h = _check("size_m", level_or_size, 0.005, 2.0)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp.msh")   # gmsh picks the format from the suffix

    gmsh.initialize(["-noenv"] if hasattr(gmsh, "__version__") else [])
    try:
        gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.RandomSeed", 1)
        gmsh.model.add("housing")
        occ = gmsh.model.occ
        x0, y0, z0, x1, y1, z1 = g.cavity()
        t = g.wall
        outer = occ.addBox(x0 - t, y0 - t, z0 - t, (x1 - x0) + 2 * t, (y1 - y0) + 2 * t, (z1 - z0) + 2 * t)
        yb = y0 - t - g.base_thickness
        o = g.base_overhang
        base = occ.addBox(x0 - t - o, yb, z0 - t - o, (x1 - x0) + 2 * (t + o), g.base_thickness + 1e-3,
                          (z1 - z0) + 2 * (t + o))
        inner = occ.addBox(x0, y0, z0, x1 - x0, y1 - y0, z1 - z0)
        bosses, bores = [], []
        for name, (xc, yc, zc, r, w) in g.seats().items():
            s = 1.0 if zc > 0 else -1.0
            z_in, z_out = zc - s * w / 2, zc + s * w / 2       # seat inner/outer end
            bosses.append(occ.addCylinder(xc, yc, z_in, 0, 0, z_out - z_in, r + g.boss_wall))
            z_face = s * (z1 + t)                               # outer face of the end wall
            bores.append(occ.addCylinder(xc, yc, z_in - s * 1e-3, 0, 0, (z_face - z_in) + s * 2e-3, r))
            if abs(z_face - z_out) > 1e-4:   # narrower seat: counterbore so the bore is exactly the seat
                bores.append(occ.addCylinder(xc, yc, z_out, 0, 0, (z_face - z_out) + s * 1e-3,
                                             r + 0.5 * g.boss_wall))
        shell, _ = occ.cut([(3, outer)], [(3, inner)])
        solid, _ = occ.fuse(shell, [(3, base)] + [(3, b) for b in bosses])
        solid, _ = occ.cut(solid, [(3, b) for b in bores])
        occ.synchronize()
        vols = gmsh.model.getEntities(3)
        if len(vols) != 1:
            raise RuntimeError(f"housing geometry has {len(vols)} volumes, expected 1")
        gmsh.model.addPhysicalGroup(3, [v[1] for v in vols], name="housing")
        groups = {n: [] for n in (*SEAT_NAMES, BASE_NAME)}
        for dim, tag_s in gmsh.model.getEntities(2):
            bx = gmsh.model.getBoundingBox(dim, tag_s)
            if verbose: print("surface", tag_s, gmsh.model.getType(dim, tag_s), [round(v, 4) for v in bx])
            if abs(bx[1] - yb) < 1e-6 and abs(bx[4] - yb) < 1e-6:
                groups[BASE_NAME].append(tag_s)
                continue
            for name, (xc, yc, zc, r, w) in g.seats().items():
                # a bore face: inside the bore radius around the axis, spanning the seat axially
                tol = 3e-3   # OCC bounding boxes are padded by ~1 mm
                if (gmsh.model.getType(dim, tag_s) == "Cylinder"
                        and bx[0] > xc - r - tol and bx[3] < xc + r + tol and bx[1] > yc - r - tol
                        and bx[4] < yc + r + tol and min(abs(bx[2]), abs(bx[5])) > abs(zc) - w / 2 - tol
                        and (bx[2] + bx[5]) * zc > 0):
                    groups[name].append(tag_s)
        for name, tags in groups.items():
            if not tags:
                raise RuntimeError(f"no surface found for {name}")
            gmsh.model.addPhysicalGroup(2, tags, name=name)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.2 * h)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 12)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)
        gmsh.option.setNumber("Mesh.ElementOrder", 1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 0)
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.optimize("Netgen")
        gmsh.model.mesh.renumberNodes()
        _, coords, _ = gmsh.model.mesh.getNodes()
        n_nodes = len(coords) // 3
        types, el_tags, _ = gmsh.model.mesh.getElements(3)
        n_tets = sum(len(e) for ty, e in zip(types, el_tags) if ty == 4)
        gmsh.write(str(tmp))
        os.replace(tmp, out)
    finally:
        gmsh.finalize()
        tmp.unlink(missing_ok=True)
    return {"file": str(out), "n_nodes": int(n_nodes), "n_tets": int(n_tets), "size_m": h,
            "geometry": asdict(g)}


def sha256(path) -> str:
    """sha256 hex digest of a file."""
    d = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            d.update(chunk)
    return d.hexdigest()


def write_registry(entries: list[dict]) -> Path:
    """Write ``registry.json`` of :data:`MESH_DIR` (committed meshes: file, sha256, unit, counts, level)."""
    reg = {"length_unit": "m", "meshes": entries}
    return save_bytes_atomic(MESH_DIR / "registry.json", (json.dumps(reg, indent=2) + "\n").encode())


def commit(level: str = "coarse", verbose: bool = False) -> dict:
    """Regenerate a committed mesh into :data:`MESH_DIR` and rewrite the registry (run from a checkout)."""
    if level not in COMMITTED:
        raise ValueError(f"level = {level!r} is invalid: only {sorted(COMMITTED)} are committed")
    out = MESH_DIR / COMMITTED[level]
    info = build(level, out, verbose=verbose)
    write_registry([{"level": level, "file": COMMITTED[level], "sha256": sha256(out),
                     "length_unit": "m", "n_nodes": info["n_nodes"], "n_tets": info["n_tets"],
                     "size_m": info["size_m"], "generator": "gearbox_mbs/fem/housing_geometry.py",
                     "seat_sets": list(SEAT_NAMES), "base_set": BASE_NAME, "geometry": info["geometry"]}])
    return info
