"""Look at the housing: VTU files (meshio) of mode shapes and vibration time series, PNG of first modes.

Open ``*.vtu`` or the ``*.pvd`` collection in ParaView; use the "Warp By Vector" filter on ``mode_XX`` or
``displacement``.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from gearbox_mbs.fem.craig_bampton import ReducedHousing
from gearbox_mbs.io import save_bytes_atomic


def reduced_modes(housing: ReducedHousing, n: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """First ``n`` base-clamped modes of the reduced model: frequencies [Hz], nodal shapes (n, nodes, 3).

    Each shape is scaled to a maximum nodal displacement of 1 (dimensionless).
    """
    from scipy.linalg import eigh
    Kr, Mr = housing.stiffness_reduced, housing.mass_reduced
    lam, V = eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), subset_by_index=[0, min(n, len(Kr)) - 1])
    shapes = (housing.mode_basis @ V).T.reshape(V.shape[1], -1, 3)
    scale = np.linalg.norm(shapes, axis=2).max(axis=1)
    shapes = shapes / scale[:, None, None]
    return np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi), shapes


def _mesh(housing: ReducedHousing, point_data: dict):
    import meshio
    cell = "tetra" if housing.tets.shape[1] == 4 else "tetra10"
    return meshio.Mesh(np.asarray(housing.points, float), [(cell, np.asarray(housing.tets))],
                       point_data=point_data)


def save_vtu_atomic(mesh, path) -> Path:
    """Write a meshio ``mesh`` as a VTK XML unstructured grid (``.vtu``) to ``path`` atomically: rendered by
    meshio into a scratch folder (its vtu writer takes only a path), then written by
    :func:`gearbox_mbs.io.save_bytes_atomic` (temporary file in the same folder + ``os.replace``), so a failed
    write leaves an existing ``path`` untouched.

    ``mesh.field_data`` (numeric arrays) is written into the file too: meshio 5.3 reads it but drops it when
    writing.
    """
    import tempfile

    import meshio
    with tempfile.TemporaryDirectory(prefix="gearbox_mbs_vtu_") as scratch:
        tmp = Path(scratch) / "mesh.vtu"
        meshio.write(str(tmp), mesh, file_format="vtu")
        data = tmp.read_bytes()
    if mesh.field_data:
        data = _with_vtu_field_data(data, mesh.field_data)
    return save_bytes_atomic(path, data)


def _with_vtu_field_data(vtu: bytes, field_data: dict) -> bytes:
    """``vtu`` (a VTK XML unstructured grid) with ``<FieldData>`` inserted (ASCII ``DataArray`` per entry)."""
    if b"<FieldData" in vtu:            # a meshio that writes it itself
        return vtu
    rows = []
    for name, data in field_data.items():
        a = np.asarray(data).ravel()
        if a.dtype.kind == "f":
            vtype, vals = "Float64", " ".join(f"{v:.17g}" for v in a.astype(float))
        elif a.dtype.kind in "iub":
            vtype, vals = "Int64", " ".join(str(int(v)) for v in a)
        else:
            raise ValueError(f"field_data[{name!r}] has dtype {a.dtype}: must be numeric")
        rows.append(f'<DataArray type="{vtype}" Name={quoteattr(str(name))} NumberOfTuples="{a.size}" '
                    f'format="ascii">{vals}</DataArray>')
    block = ("<UnstructuredGrid>\n<FieldData>\n" + "\n".join(rows) + "\n</FieldData>").encode()
    if vtu.count(b"<UnstructuredGrid>") != 1:
        raise ValueError("not a single VTK XML UnstructuredGrid; cannot add field data")
    return vtu.replace(b"<UnstructuredGrid>", block, 1)


def write_modes_vtu(housing: ReducedHousing, path, n: int = 10) -> Path:
    """Write one ``.vtu`` with point fields ``mode_01 … mode_NN`` (unit-max shapes) and interface masks.

    Parameters
    ----------
    housing : reduced housing; path : output ``.vtu`` file; n : number of modes

    Returns
    -------
    the written path (the frequencies [Hz] are in the field names' order in ``mode_frequencies_hz``,
    stored as field data)
    """
    f, shapes = reduced_modes(housing, n)
    pd = {f"mode_{k + 1:02d}": shapes[k] for k in range(len(f))}
    for name in housing.interface_names:
        mask = np.zeros(housing.n_nodes, dtype=np.int32)
        mask[housing.interface_nodes[name]] = 1
        pd[name] = mask
    m = _mesh(housing, pd)
    m.field_data = {"mode_frequencies_hz": np.asarray(f)}
    return save_vtu_atomic(m, path)


def write_time_series_vtu(housing: ReducedHousing, folder, time_s, modal_q, every: int = 1,
                          stem: str = "housing") -> Path:
    """Write the housing vibration as ``stem_NNNNN.vtu`` frames plus a ParaView ``stem.pvd`` collection.

    Parameters
    ----------
    housing : reduced housing
    folder : output folder
    time_s : (nt,) time [s]
    modal_q : (nt, m) modal coordinates (e.g. from :meth:`HousingHandles.modal_history`)
    every : write every ``every``-th sample [-]

    Returns
    -------
    path of the ``.pvd`` file; each frame holds point field ``displacement`` [m]
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = np.asarray(time_s, float)
    q = np.asarray(modal_q, float)
    if q.shape != (len(t), housing.mode_basis.shape[1]):
        raise ValueError(f"modal_q has shape {q.shape}, expected ({len(t)}, {housing.mode_basis.shape[1]})")
    rows = []
    for k in range(0, len(t), max(1, int(every))):
        name = f"{stem}_{k:05d}.vtu"
        save_vtu_atomic(_mesh(housing, {"displacement": housing.nodal_displacement(q[k])}), folder / name)
        rows.append(f'    <DataSet timestep="{t[k]:.9g}" part="0" file={quoteattr(name)}/>')
    pvd = folder / f"{stem}.pvd"
    save_bytes_atomic(pvd, ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                            + "\n".join(rows) + "\n  </Collection>\n</VTKFile>\n").encode())
    return pvd


def plot_modes(housing: ReducedHousing, n: int = 6, amplitude_m: float | None = None):
    """Figure of the first ``n`` base-clamped modes: deformed surface coloured by |u|.

    Parameters
    ----------
    housing : reduced housing; n : number of modes
    amplitude_m : drawn maximum displacement [m] (default 8 % of the housing size)

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    f, shapes = reduced_modes(housing, n)
    p = housing.points
    size = float(np.ptp(p, axis=0).max())
    amp = 0.08 * size if amplitude_m is None else float(amplitude_m)
    tri = housing.surface
    cols = min(3, len(f))
    rows = int(np.ceil(len(f) / cols))
    fig = plt.figure(figsize=(4.2 * cols, 3.8 * rows))
    cmap = plt.get_cmap("viridis")
    for k in range(len(f)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        q = p + amp * shapes[k]
        mag = np.linalg.norm(shapes[k], axis=1)[tri].mean(axis=1)
        # drawn as (x, z, y): shaft axis horizontal into the page, y up
        poly = Poly3DCollection(q[tri][:, :, [0, 2, 1]], facecolors=cmap(mag), edgecolors="none")
        ax.add_collection3d(poly)
        lo, hi = q.min(axis=0), q.max(axis=0)
        ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[2], hi[2]); ax.set_zlim(lo[1], hi[1])
        ax.set_box_aspect((hi[0] - lo[0], hi[2] - lo[2], hi[1] - lo[1]))
        ax.set_xlabel("x [m]"); ax.set_ylabel("z [m]"); ax.set_zlabel("y [m]")
        ax.set_title(f"mode {k + 1}: {f[k]:.1f} Hz")
        ax.view_init(elev=20, azim=-60)
    fig.suptitle("Housing modes (reduced model, base clamped, seats rigid)")
    fig.tight_layout()
    return fig
