"""Eigenfrequencies of a shaft alone (beam model) — for checks against beam theory and for comparing
discretisations (e.g. the coarse shafts used for speed against the seed's 100/106 elements)."""

from __future__ import annotations

import numpy as np

from gearbox_mbs.inputs.train import Shaft
from gearbox_mbs.mbs.shaft import node_positions, P_REF_Z, section_properties


def shaft_frequencies(shaft: Shaft, supports=(), n_modes: int = 6, point_masses=()) -> np.ndarray:
    """Lowest non-zero natural frequencies [Hz] of ``shaft`` as an Exudyn beam model, at rest.

    Parameters
    ----------
    shaft : the shaft (its ``n_elements`` and sections)
    supports : axial positions [m] with pinned supports (x, y translations fixed; z fixed at the first)
    n_modes : number of frequencies returned (rigid-body and torsional zero modes dropped)
    point_masses : ((z [m], mass [kg], polar [kg·m²], diametral [kg·m²]), …) rigid bodies on nodes
    """
    import exudyn as exu
    import exudyn.itemInterface as eii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    req = list(supports) + [p[0] for p in point_masses]
    z = node_positions(shaft, req)
    nodes = [mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=[0, 0, float(zi)] + list(P_REF_Z))) for zi in z]
    for e in range(len(z) - 1):
        sp = section_properties(shaft.segment_at(0.5 * (z[e] + z[e + 1])), shaft)
        sec = exu.BeamSection()
        sec.stiffnessMatrix = sp["stiffness"]
        sec.massPerLength = sp["mass_per_length"]
        sec.inertia = sp["inertia"]
        mbs.AddObject(eii.ObjectBeamGeometricallyExact(nodeNumbers=[nodes[e], nodes[e + 1]],
                                                       length=float(z[e + 1] - z[e]), sectionData=sec))
    for zp, m, jp, jd in point_masses:
        i = int(np.argmin(np.abs(z - zp)))
        mbs.AddObject(eii.ObjectRigidBody(nodeNumber=nodes[i], mass=m, inertia=[jp, jd, jd, 0, 0, 0]))
    ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0, 0, 0]))
    mg = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    for k, zs in enumerate(supports):
        i = int(np.argmin(np.abs(z - zs)))
        for c in ((0, 1, 2) if k == 0 else (0, 1)):
            mn = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=nodes[i], coordinate=c))
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[mg, mn]))
    mbs.Assemble()
    vals, _ = exu.solver.ComputeODE2Eigenvalues(mbs, useSparseSolver=False, convert2Frequencies=False,
                                                useAbsoluteValues=True, ignoreAlgebraicEquations=False)
    om2 = np.sort(np.asarray(vals, float))
    f = np.sqrt(np.abs(om2)) / (2 * np.pi)
    f = f[f > 0.5]                        # drop (numerically) zero rigid-body / free-spin modes
    return f[:n_modes]


def _uniform_section(shaft: Shaft) -> tuple[float, ...]:
    """E [Pa], G [Pa], ρ [kg/m³], A [m²], I [m⁴], κ [-] of the shaft's first segment (uniform-beam checks)."""
    sp = section_properties(shaft.segments[0], shaft)
    mat = shaft.material
    return mat.youngs_modulus, mat.shear_modulus, mat.density, sp["area"], sp["I"], sp["kappa"]


def timoshenko_pinned(shaft: Shaft, n: int) -> float:
    """Closed-form n-th [-] bending frequency [Hz] of a uniform pinned–pinned Timoshenko beam (the shaft's
    first segment section over its full length): the smaller root of
    ρ²I/(κG) ω⁴ − [ρA + ρI k²(1 + E/(κG))] ω² + EI k⁴ = 0, k = nπ/L (Timoshenko 1921; Han, Benaroya &
    Wei, JSV 225 (1999) 935, eq. for the hinged–hinged case)."""
    E, G, rho, A, I, kap = _uniform_section(shaft)
    k = n * np.pi / shaft.length
    a = rho * rho * I / (kap * G)
    b = -(rho * A + rho * I * k * k * (1 + E / (kap * G)))
    c = E * I * k**4
    om2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return float(np.sqrt(om2) / (2 * np.pi))


def timoshenko_fe(shaft: Shaft, n_elements: int = 800, supports: str = "free", n_modes: int = 3) -> np.ndarray:
    """Bending frequencies [Hz] of a uniform Timoshenko beam (the shaft's first segment over its length)
    by an independent fine-mesh planar solution (pure numpy): two-node elements with linear deflection
    and rotation and one-point shear integration (locking-free, converging O(h²) to Timoshenko theory),
    consistent translational and rotary inertia. ``n_elements`` [-]; ``supports``: 'free' (free–free) or
    'pinned'; ``n_modes`` frequencies returned [-]. Checked against :func:`timoshenko_pinned` (the closed
    form) in the tests."""
    import scipy.sparse as sps
    from scipy.sparse.linalg import eigsh

    E, G, rho, A, I, kap = _uniform_section(shaft)
    n = int(n_elements)
    le = shaft.length / n
    kb = E * I / le * np.array([[0, 0, 0, 0], [0, 1, 0, -1], [0, 0, 0, 0], [0, -1, 0, 1]], float)
    B = np.array([-1 / le, -0.5, 1 / le, -0.5])
    ke = kb + kap * G * A * le * np.outer(B, B)
    me = np.zeros((4, 4))
    me[np.ix_([0, 2], [0, 2])] = rho * A * le / 6 * np.array([[2, 1], [1, 2]])
    me[np.ix_([1, 3], [1, 3])] = rho * I * le / 6 * np.array([[2, 1], [1, 2]])
    N = 2 * (n + 1)
    rows = (2 * np.arange(n)[:, None, None] + np.arange(4)[None, :, None]) * np.ones((1, 1, 4), int)
    cols = np.transpose(rows, (0, 2, 1))
    K = sps.coo_matrix((np.tile(ke, (n, 1, 1)).ravel(), (rows.ravel(), cols.ravel())), shape=(N, N)).tocsc()
    M = sps.coo_matrix((np.tile(me, (n, 1, 1)).ravel(), (rows.ravel(), cols.ravel())), shape=(N, N)).tocsc()
    keep = np.arange(N) if supports == "free" else np.setdiff1d(np.arange(N), [0, N - 2])
    K = K[keep][:, keep]
    M = M[keep][:, keep]
    # shift-invert below zero: the lowest eigenvalues including the free–free rigid-body zeros
    w2 = np.sort(eigsh(K, k=n_modes + 3, M=M, sigma=-1.0, which="LM", return_eigenvectors=False))
    f = np.sqrt(np.abs(w2)) / (2 * np.pi)
    return f[f > 1.0][:n_modes]
