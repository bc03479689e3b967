"""Load and validate linear tetrahedral meshes (any format meshio reads) with named node sets.

A :class:`TetMesh` holds node coordinates [m], 4-node tetrahedra (positive volume), named node sets
(the bearing seats and the mounting base) and the outer surface triangles. Bad input gives one clear
:class:`MeshError` (a ``ValueError``): missing file, unreadable file, no tetrahedra, inverted or
degenerate elements, disconnected parts, missing/empty/overlapping node sets.

Node sets are looked up by name, in this order, in meshio's ``point_sets`` (e.g. Abaqus ``*NSET``),
``cell_sets`` (e.g. gmsh physical groups on surfaces: the nodes of those cells) and ``point_data``
(a non-zero integer/boolean mask per node, e.g. in a ``.vtu``).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from gearbox_mbs.fem.tet_fe import TET10_EDGES, to_quadratic

#: the four seat interfaces of the seed 002/003 gearbox housing and its mounting base
SEAT_NAMES = ("seat-input-fixed", "seat-input-floating", "seat-output-a", "seat-output-b")
BASE_NAME = "base"

#: outward faces of a positively oriented tetrahedron (local node numbers)
_TET_FACES = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


class MeshError(ValueError):
    """A mesh that cannot be used: the message says what is wrong and where."""


@dataclass(frozen=True)
class TetMesh:
    """A validated linear tetrahedral mesh.

    Attributes
    ----------
    points : (n, 3) node coordinates [m]
    tets : (ne, 4) node indices of each tetrahedron, positive volume; (ne, 10) after
        :func:`to_quadratic_mesh` (corners first, then mid-edge nodes, meshio ``tetra10`` order)
    node_sets : name → sorted node indices
    source : where the mesh came from (file name or description)
    """

    points: np.ndarray
    tets: np.ndarray
    node_sets: dict = field(default_factory=dict)
    source: str = ""

    @property
    def n_nodes(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_tets(self) -> int:
        return int(self.tets.shape[0])

    def content_hash(self) -> str:
        """sha256 of coordinates, connectivity and node sets (independent of the file format)."""
        d = hashlib.sha256()
        d.update(np.ascontiguousarray(self.points, dtype="<f8").tobytes())
        d.update(np.ascontiguousarray(self.tets, dtype="<i8").tobytes())
        for name in sorted(self.node_sets):
            d.update(name.encode())
            d.update(np.ascontiguousarray(self.node_sets[name], dtype="<i8").tobytes())
        return d.hexdigest()

    def surface_triangles(self) -> np.ndarray:
        """(nf, 3) outer-surface triangles, outward oriented (faces that belong to one tet only)."""
        return surface_triangles(self.tets)


def tet_volumes(points: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Signed volumes [m³] of the tetrahedra (positive for the meshio/VTK node order)."""
    p = points[tets]
    return np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0]) / 6.0


def surface_triangles(tets: np.ndarray) -> np.ndarray:
    """Boundary faces of a tet mesh, vectorised (a face shared by two tets is interior)."""
    faces = tets[:, _TET_FACES].reshape(-1, 3)
    key = np.sort(faces, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return faces[counts[inv.ravel()] == 1]


def n_connected_parts(n_nodes: int, tets: np.ndarray) -> tuple[int, np.ndarray]:
    """Number of connected parts of the mesh and the part label of every node."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    i = np.repeat(tets[:, 0], 3)
    j = tets[:, 1:].ravel()
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(n_nodes, n_nodes))
    return connected_components(g, directed=False)


def from_arrays(points, tets, node_sets: dict | None = None, source: str = "arrays",
                required_sets=(), allow_flip: bool = True) -> TetMesh:
    """Validate arrays and build a :class:`TetMesh`.

    Parameters
    ----------
    points : (n, 3) coordinates [m]
    tets : (ne, 4) node indices
    node_sets : name → node indices
    required_sets : names that must exist and be non-empty
    allow_flip : accept a mesh whose tets are *all* negatively oriented (the opposite node-order
        convention) and reorder them; a mix of orientations is an error
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
        raise MeshError(f"{source}: points must be a finite (n, 3) array, got shape {pts.shape}")
    t = np.asarray(tets)
    if t.size == 0:
        raise MeshError(f"{source}: the mesh has no tetrahedra")
    if t.ndim != 2 or t.shape[1] != 4:
        raise MeshError(f"{source}: tetrahedra must be an (ne, 4) array, got shape {t.shape}")
    t = t.astype(np.int64)
    if t.min() < 0 or t.max() >= len(pts):
        raise MeshError(f"{source}: tetrahedron node index out of range [0, {len(pts) - 1}]")
    sets = {k: np.unique(np.asarray(v, dtype=np.int64)) for k, v in (node_sets or {}).items()}

    # drop points no tet uses (e.g. geometry points), renumber sets
    used = np.unique(t)
    if len(used) < len(pts):
        new = -np.ones(len(pts), dtype=np.int64)
        new[used] = np.arange(len(used))
        pts, t = pts[used], new[t]
        sets = {k: new[v[(v >= 0) & (v < len(new))]] for k, v in sets.items()}
        sets = {k: np.unique(v[v >= 0]) for k, v in sets.items()}

    vol = tet_volumes(pts, t)
    scale = max(float(np.ptp(pts, axis=0).max()), 1e-300) ** 3
    bad = np.abs(vol) <= 1e-12 * scale
    if bad.any():
        raise MeshError(f"{source}: {int(bad.sum())} degenerate (zero-volume) tetrahedra, first: element "
                        f"{int(np.flatnonzero(bad)[0])}")
    neg = vol < 0
    if neg.all() and allow_flip:
        t = t[:, [0, 2, 1, 3]]
    elif neg.any():
        raise MeshError(f"{source}: {int(neg.sum())} of {len(t)} tetrahedra are inverted (negative volume), "
                        f"first: element {int(np.flatnonzero(neg)[0])}")

    n_parts, labels = n_connected_parts(len(pts), t)
    if n_parts > 1:
        sizes = np.bincount(labels)
        raise MeshError(f"{source}: the mesh has {n_parts} disconnected parts (node counts "
                        f"{sorted(sizes.tolist(), reverse=True)[:5]}); a housing must be one piece")

    for name in required_sets:
        if name not in sets:
            raise MeshError(f"{source}: node set {name!r} not found; available: {sorted(sets) or 'none'}")
        if len(sets[name]) == 0:
            raise MeshError(f"{source}: node set {name!r} is empty")
    req = list(required_sets)
    for a in range(len(req)):
        for b in range(a + 1, len(req)):
            common = np.intersect1d(sets[req[a]], sets[req[b]])
            if len(common):
                raise MeshError(f"{source}: node sets {req[a]!r} and {req[b]!r} share {len(common)} nodes; "
                                "interface sets must be disjoint")
    return TetMesh(points=pts, tets=t, node_sets=sets, source=source)


def load_mesh(path, seat_names=SEAT_NAMES, base_name: str = BASE_NAME, length_unit_m: float = 1.0) -> TetMesh:
    """Read a tetrahedral mesh file (``.msh``, ``.vtu``, ``.inp``, … anything meshio reads).

    Parameters
    ----------
    path : mesh file
    seat_names : names of the seat node sets (required, non-empty, disjoint)
    base_name : name of the mounting base node set (required)
    length_unit_m : length of one file unit in metres [m] (1.0 for files in m, 1e-3 for mm)

    Raises
    ------
    FileNotFoundError if the file does not exist; :class:`MeshError` for any mesh problem.
    """
    import meshio

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "mesh file not found", str(path))
    try:
        import contextlib
        import io
        # meshio's readers print to stdout/stderr and may even call sys.exit on unknown content
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            m = meshio.read(str(path))
    except (Exception, SystemExit) as err:  # meshio raises many types
        raise MeshError(f"{path}: cannot read mesh: {type(err).__name__}: {err}") from None
    blocks = [(i, c) for i, c in enumerate(m.cells) if c.type == "tetra"]
    if not blocks:
        types = sorted({c.type for c in m.cells})
        hint = " (quadratic tetra10 meshes are not supported: export linear tets)" if "tetra10" in types else ""
        raise MeshError(f"{path}: the mesh has no tetrahedra (cell types: {types or 'none'}){hint}")
    tets = np.vstack([c.data for _, c in blocks])

    sets: dict[str, np.ndarray] = {}
    for name, idx in (m.point_sets or {}).items():
        sets[name] = np.asarray(idx, dtype=np.int64)
    for name, per_block in (m.cell_sets or {}).items():
        if name in sets or name.startswith("gmsh:"):
            continue
        nodes = [np.asarray(m.cells[b].data)[np.asarray(ix, dtype=np.int64)].ravel()
                 for b, ix in enumerate(per_block) if ix is not None and len(ix)]
        sets[name] = np.unique(np.concatenate(nodes)) if nodes else np.zeros(0, dtype=np.int64)
    for name, data in (m.point_data or {}).items():
        if name not in sets and np.asarray(data).ndim == 1:
            sets[name] = np.flatnonzero(np.asarray(data) != 0)
    length = float(length_unit_m)
    if not (length > 0 and np.isfinite(length)):
        raise ValueError(f"length_unit_m = {length_unit_m!r} is invalid: must be > 0 m")
    return from_arrays(np.asarray(m.points, dtype=float)[:, :3] * length, tets, sets, source=str(path),
                       required_sets=(base_name, *seat_names))


def to_quadratic_mesh(mesh: TetMesh) -> TetMesh:
    """The same mesh with straight-sided 10-node tets; a node set gains the mid-edge nodes of its edges.

    Corner nodes keep their indices (0 … n−1), so node sets, sensors and surface triangles of the linear
    mesh stay valid.
    """

    if mesh.tets.shape[1] == 10:
        return mesh
    points, tets10 = to_quadratic(mesh.points, mesh.tets)
    edges = np.sort(mesh.tets[:, TET10_EDGES].reshape(-1, 2), axis=1)
    uniq = np.unique(edges, axis=0)           # the same order to_quadratic numbered the mid nodes in
    sets = {}
    for name, nodes in mesh.node_sets.items():
        inset = np.zeros(mesh.n_nodes, dtype=bool)
        inset[nodes] = True
        mids = mesh.n_nodes + np.flatnonzero(inset[uniq[:, 0]] & inset[uniq[:, 1]])
        sets[name] = np.concatenate([nodes, mids])
    return TetMesh(points=points, tets=tets10, node_sets=sets, source=f"{mesh.source} (tet10)")


def surface_node_weights(mesh: TetMesh, nodes: np.ndarray) -> np.ndarray:
    """Area weights (sum 1) of ``nodes`` from the surface triangles whose 3 nodes all lie in ``nodes``."""
    tri = mesh.surface_triangles()
    inset = np.zeros(mesh.n_nodes, dtype=bool)
    inset[nodes] = True
    tri = tri[inset[tri].all(axis=1)]
    w = np.zeros(mesh.n_nodes)
    if len(tri):
        p = mesh.points[tri]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        np.add.at(w, tri.ravel(), np.repeat(area / 3.0, 3))
    w = w[nodes]
    if w.sum() <= 0:  # a set that is not a surface patch: uniform weights
        w = np.ones(len(nodes))
    return w / w.sum()
