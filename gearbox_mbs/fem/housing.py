"""High-level housing access: mesh level or file → validated mesh → FE → cached Craig–Bampton model.

>>> from gearbox_mbs.fem.housing import load_housing
>>> h = load_housing("coarse", n_modes=30)        # doctest: +SKIP
>>> h.f_reduced_hz[:3], h.seat_names              # doctest: +SKIP

Levels: ``"coarse"`` is the mesh shipped with the package (:data:`MESH_DIR`, its sha256 checked against
``registry.json``); ``"full"`` (≈ 9,950 nodes / 32k tets, like the seed's 9,351 nodes / 29,871 tets) is
generated with gmsh by :mod:`gearbox_mbs.fem.housing_geometry` on first use into the ``meshes/`` folder of the
per-user cache (:mod:`gearbox_mbs.cache`). Any other value is a mesh file readable by meshio with named seat
and base node sets. Reductions are cached in the ``housing/`` folder of the same cache.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from gearbox_mbs.cache import folder, load_verified, USER_CACHE
from gearbox_mbs.errors import check_int
from gearbox_mbs.fem.craig_bampton import eigsh_spd, reduce_housing, ReducedHousing
from gearbox_mbs.fem.housing_geometry import build, HousingGeometry, LEVEL_SIZE_M, MESH_DIR, sha256
from gearbox_mbs.fem.mesh import (BASE_NAME, load_mesh, MeshError, SEAT_NAMES, surface_node_weights, TetMesh,
                                  to_quadratic_mesh)
from gearbox_mbs.fem.tet_fe import stiffness_mass
from gearbox_mbs.inputs.material import Material, SEED002_STEEL
from gearbox_mbs.io import load_npz, save_bytes_atomic, save_npz_atomic

LEVELS = ("coarse", "full")
ELEMENTS = ("tet4", "tet10")

#: element of the *gearbox* housing per mesh level when the caller does not choose one (Simulation, `run`,
#: `study`, sweeps). Linear tets lock in the 50 mm walls (first base-clamped mode: coarse tet4 298.5 Hz,
#: full tet4 251.5 Hz against coarse tet10 145.6 Hz and full tet10 (61k nodes) 138.7 Hz — validation/housing.md),
#: so predictions use quadratic tets; tet4 stays available (and is load_housing's own default, the fast
#: element of the FE/reduction tests). Costs: validation/housing.md "Element choice".
DEFAULT_GEARBOX_ELEMENT = {"coarse": "tet10", "full": "tet10"}


def default_element(level_or_file) -> str:
    """The gearbox housing element of a mesh level (:data:`DEFAULT_GEARBOX_ELEMENT`; ``"tet10"`` for a file)."""
    return DEFAULT_GEARBOX_ELEMENT.get(str(level_or_file), "tet10")


def _generated_mesh(level: str, cache_dir) -> Path:
    """The generated mesh of ``level`` in the cache, named by its generator inputs and checked on reuse."""
    import gmsh
    inputs = {"level": level, "size_m": LEVEL_SIZE_M[level], "geometry": asdict(HousingGeometry()),
              "gmsh": getattr(gmsh, "__version__", "?"), "generator": 1}
    key = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()[:16]
    path = folder(cache_dir, "meshes") / f"housing_{level}_{key}.msh"
    stamp = path.with_suffix(".sha256")
    if path.is_file() and load_verified(path, sha256, lambda h: stamp.is_file() and h == stamp.read_text().strip()):
        return path
    build(level, path)
    save_bytes_atomic(stamp, sha256(path).encode())
    return path


def mesh_file(level_or_file, cache_dir=USER_CACHE) -> Path:
    """The mesh file of a level (generating ``full`` into the cache folder on first use) or the given path.

    ``cache_dir``: folder of generated meshes (default, and for ``None``: ``meshes/`` of the per-user cache).
    """
    if level_or_file == "coarse":
        reg = json.loads((MESH_DIR / "registry.json").read_text())
        entry = next(e for e in reg["meshes"] if e["level"] == "coarse")
        path = MESH_DIR / entry["file"]
        if not path.is_file():
            raise FileNotFoundError(2, "packaged coarse mesh missing", str(path))
        if sha256(path) != entry["sha256"]:
            raise MeshError(f"{path}: sha256 differs from its registry.json; regenerate with "
                            "`python meshes/housing_gmsh.py coarse --commit`")
        return path
    if level_or_file == "full":
        return _generated_mesh("full", USER_CACHE if cache_dir is None else cache_dir)
    return Path(level_or_file)


def load_tet_mesh(level_or_file="coarse", seat_names=SEAT_NAMES, base_name: str = BASE_NAME,
                  length_unit_m: float = 1.0, cache_dir=USER_CACHE) -> TetMesh:
    """Validated :class:`~gearbox_mbs.fem.mesh.TetMesh` of a level or file (see module docstring)."""
    return load_mesh(mesh_file(level_or_file, cache_dir), seat_names=seat_names, base_name=base_name,
                     length_unit_m=length_unit_m)


def load_housing(level_or_file="coarse", n_modes: int = 30, material: Material = SEED002_STEEL,
                 seat_names=SEAT_NAMES, base_name: str = BASE_NAME, length_unit_m: float = 1.0,
                 cache_dir=USER_CACHE, use_cache: bool = True, element: str = "tet4") -> ReducedHousing:
    """Reduced (Craig–Bampton) housing of a mesh level or file.

    Parameters
    ----------
    level_or_file : ``"coarse"``, ``"full"`` or a mesh file path
    n_modes : fixed-interface normal modes [-] (the gearbox uses ≥ 30)
    material : E [Pa], ν [-], ρ [kg/m³] (default: steel, seed 002)
    seat_names, base_name : node-set names of the interfaces (base = reference frame, clamped)
    length_unit_m : length of one mesh-file unit [m]
    cache_dir : reduction cache folder (default: ``housing/`` of the per-user cache, :mod:`gearbox_mbs.cache`;
        ``None`` disables the cache); generated meshes always go to the per-user cache
    use_cache : reuse a cached reduction
    element : ``"tet4"`` or ``"tet10"`` (quadratic: mid-edge nodes added to the mesh)

    Returns
    -------
    ReducedHousing (``.cached`` tells whether it came from the cache)
    """
    mesh = load_tet_mesh(level_or_file, seat_names, base_name, length_unit_m)
    return reduce_housing(mesh, n_modes=n_modes, material=material, base_name=base_name,
                          seat_names=seat_names, cache_dir=cache_dir, use_cache=use_cache, element=element)


def rbe2_transformation(mesh: TetMesh, clamped: str | None = BASE_NAME, rigid_sets=SEAT_NAMES,
                        centres: dict | None = None):
    """Sparse map T from the constrained coordinates to all nodal DOFs: u = T q.

    ``q`` = [DOFs of the nodes in no set (3 each), then per rigid set its centre translation (3) and
    rotation vector (3)]; nodes of ``clamped`` are fixed, nodes of each rigid set follow
    u_i = u_c + θ × (x_i − c) (an RBE2 element). This is the exact FE counterpart of the
    Craig–Bampton interfaces.

    Parameters
    ----------
    mesh : tet mesh; clamped : fixed node set (or ``None``); rigid_sets : names of the RBE2 sets
    centres : name → reference point c [m] (default: area-weighted centre of the set)

    Returns
    -------
    T : (3n, nq) CSR matrix; index : dict name → slice of q for each rigid set
    """
    import scipy.sparse as sp

    n = mesh.n_nodes
    role = -np.ones(n, dtype=np.int64)          # -1 free, -2 clamped, k rigid set k
    if clamped is not None:
        role[mesh.node_sets[clamped]] = -2
    for k, name in enumerate(rigid_sets):
        nodes = mesh.node_sets[name]
        if np.any(role[nodes] != -1):
            raise MeshError(f"node set {name!r} overlaps another interface set")
        role[nodes] = k
    free = np.flatnonzero(role == -1)
    n_free = 3 * len(free)
    rows, cols, vals = [(3 * free[:, None] + np.arange(3)).ravel()], [np.arange(n_free)], [np.ones(n_free)]
    index = {}
    for k, name in enumerate(rigid_sets):
        nodes = mesh.node_sets[name]
        c = (centres or {}).get(name)
        if c is None:
            c = surface_node_weights(mesh, nodes) @ mesh.points[nodes]
        r = mesh.points[nodes] - np.asarray(c, float)
        q0 = n_free + 6 * k
        index[name] = slice(q0, q0 + 6)
        for a in range(3):                     # translations
            rows.append(3 * nodes + a); cols.append(np.full(len(nodes), q0 + a)); vals.append(np.ones(len(nodes)))
        # θ × r: rows x, y, z against θx, θy, θz
        for a, b, sgn, comp in ((1, 0, -1, 2), (2, 0, 1, 1), (0, 1, 1, 2), (2, 1, -1, 0), (0, 2, -1, 1), (1, 2, 1, 0)):
            rows.append(3 * nodes + a); cols.append(np.full(len(nodes), q0 + 3 + b)); vals.append(sgn * r[:, comp])
    T = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(3 * n, n_free + 6 * len(rigid_sets))).tocsr()
    return T, index


#: below this many (constrained) DOF ``full_fe_frequencies(solver="auto")`` takes SuperLU: PARDISO's set-up (≈ 1 s)
#: dominates small problems (coarse tet4, 5.4k DOF: SuperLU 0.3 s, PARDISO 1.1–1.5 s; coarse tet10, 33k DOF: both
#: 3–7 s; full tet10, 183k DOF: PARDISO 78 s against SciPy's eigsh 868 s, validation/housing.md)
SMALL_FE_DOF = 20000


def full_fe_frequencies(mesh: TetMesh, n: int = 10, material: Material = SEED002_STEEL,
                        clamped: str | None = BASE_NAME, rigid_sets=SEAT_NAMES, matrices=None,
                        centres: dict | None = None, solver: str = "auto") -> np.ndarray:
    """Lowest ``n`` eigenfrequencies [Hz] of the full FE model (sparse shift-invert Lanczos).

    The shift-invert operator is factorised by the fastest installed sparse solver
    (:func:`gearbox_mbs.fem.craig_bampton.eigsh_spd`: PARDISO, CHOLMOD, else SciPy's SuperLU with a symmetric
    ordering), as in the Craig–Bampton reduction; below :data:`SMALL_FE_DOF` by SuperLU.

    Parameters
    ----------
    mesh : tet mesh
    n : number of frequencies [-]
    material : elastic constants and density
    clamped : node set whose nodes are fixed (``None``: free housing, 6 near-zero rigid-body modes first)
    rigid_sets : node sets made rigid (RBE2, massless master) as in the reduced model; ``()`` for none
    matrices : optional precomputed (K [N/m], M [kg])
    centres : name → RBE2 reference point [m] (default: area-weighted centre of the set)
    solver : ``"auto"`` or one of :data:`gearbox_mbs.fem.craig_bampton.SOLVERS` (any installed one gives the
        same frequencies to round-off)
    """
    K, M = matrices if matrices is not None else stiffness_mass(mesh.points, mesh.tets, material)
    if clamped is not None or len(rigid_sets):
        T, _ = rbe2_transformation(mesh, clamped, tuple(rigid_sets), centres)
        K, M = (T.T @ K @ T), (T.T @ M @ T)
    sigma = 0.0 if clamped is not None else -(2 * np.pi * 10.0) ** 2  # free: shift below the rigid modes
    if solver == "auto" and K.shape[0] < SMALL_FE_DOF:
        solver = "superlu"
    lam = eigsh_spd(K.tocsr(), M.tocsr(), n, sigma=sigma, solver=solver, return_eigenvectors=False)
    return np.sqrt(np.clip(np.sort(lam), 0, None)) / (2 * np.pi)


#: format version in the key of cached full-FE frequencies (3: the eigensolver's factorisation became
#: :func:`~gearbox_mbs.fem.craig_bampton.eigsh_spd`'s; frequencies equal to round-off, ≈ 1e-12 relative)
FE_CACHE_VERSION = 3


def _fe_cache_path(cache_dir, mesh_hash, material, n, clamped, rigid) -> Path:
    key = json.dumps({"mesh": mesh_hash, "mat": [material.youngs_modulus, material.poisson_ratio,
                                                 material.density], "n": n, "clamped": clamped,
                      "rigid": list(rigid), "v": FE_CACHE_VERSION}, sort_keys=True)
    return folder(cache_dir, "housing") / f"fe_{hashlib.sha256(key.encode()).hexdigest()[:20]}.npz"


def summary(level_or_file="coarse", n_modes: int = 30, n_freq: int = 10, material: Material = SEED002_STEEL,
            seat_names=SEAT_NAMES, base_name: str = BASE_NAME, length_unit_m: float = 1.0,
            cache_dir=USER_CACHE, use_cache: bool = True, element: str = "tet4") -> dict:
    """The ``gearbox-mbs housing`` figures: mesh size, full vs reduced frequencies, timing.

    Both models have the same boundary conditions: base clamped, seats rigid (RBE2) and otherwise free,
    so the comparison measures the reduction error only.

    Returns
    -------
    dict with ``n_nodes, n_tets, f_full_hz, f_reduced_hz`` (first ``n_freq`` elastic modes) [Hz],
    ``reduction_s`` [s] (of the reduction as computed, also when loaded from cache), ``cached``,
    ``load_s`` [s] (wall time of this call's reduction step), ``n_modes``, ``n_static``, ``mass_kg``.
    """

    n_freq = check_int("n_freq", n_freq, 1, 100)
    mesh = load_tet_mesh(level_or_file, seat_names, base_name, length_unit_m)
    n_lin_nodes, n_tets = mesh.n_nodes, mesh.n_tets
    if element == "tet10":
        mesh = to_quadratic_mesh(mesh)
    t0 = time.perf_counter()
    red = reduce_housing(mesh, n_modes=n_modes, material=material, base_name=base_name,
                         seat_names=seat_names, cache_dir=cache_dir, use_cache=use_cache, element=element)
    step_s = time.perf_counter() - t0
    fe_path = (_fe_cache_path(cache_dir, red.mesh_hash, material, n_freq, base_name, seat_names)
               if cache_dir is not None else None)
    f_full = None
    if fe_path is not None and use_cache and fe_path.is_file():
        f_full = load_verified(fe_path, lambda p: load_npz(p)[0]["f_full_hz"],
                               lambda f: f.shape == (n_freq,) and np.all(np.isfinite(f)))
    if f_full is None:
        f_full = full_fe_frequencies(mesh, n_freq, material, clamped=base_name, rigid_sets=seat_names,
                                     centres=red.interface_centres)
        if fe_path is not None:
            save_npz_atomic(fe_path, {"f_full_hz": f_full}, {"mesh_hash": red.mesh_hash})
    return {"mesh": str(level_or_file), "element": element, "n_nodes": mesh.n_nodes, "n_tets": n_tets,
            "n_corner_nodes": n_lin_nodes,
            "f_full_hz": [float(v) for v in f_full[:n_freq]],
            "f_reduced_hz": [float(v) for v in red.f_reduced_hz[:n_freq]],
            "reduction_s": float(red.reduction_s), "cached": bool(red.cached), "load_s": step_s,
            "n_modes": red.n_modes, "n_static": red.n_static, "mass_kg": red.total_mass,
            "boundary_conditions": f"{base_name} clamped, seats rigid (RBE2)",
            "cache_file": red.cache_file}
