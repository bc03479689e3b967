"""Shaft discretisation: node placement and beam cross-section data (pure numpy, no Exudyn here)."""

from __future__ import annotations

import math

import numpy as np

from gearbox_mbs.inputs.train import Shaft, ShaftSegment

#: Euler parameters of the node reference rotation that maps the beam axis (local x) onto global z
#: (rotation by −90° about y): R e_x = e_z, R e_y = e_y, R e_z = −e_x.
P_REF_Z = np.array([math.cos(-math.pi / 4), 0.0, math.sin(-math.pi / 4), 0.0])


def section_properties(seg: ShaftSegment, shaft: Shaft) -> dict:
    """Cross-section data of a (hollow) circular segment for a geometrically exact beam along local x.

    Returns ``stiffness`` (6×6 diag [EA, κGA, κGA, GJ, EI, EI]), ``damping`` (β × stiffness),
    ``mass_per_length`` [kg/m], ``inertia`` (3×3 ρ diag[J, I, I]) [kg·m], ``area`` [m²], ``I`` [m⁴].
    """
    mat = shaft.material
    do, di = seg.outer_diameter, seg.inner_diameter
    area = math.pi / 4 * (do**2 - di**2)
    I = math.pi / 64 * (do**4 - di**4)
    J = 2 * I
    nu = mat.poisson_ratio
    if shaft.shear_coefficient is not None:
        kappa = shaft.shear_coefficient
    else:
        # Cowper (1966) for a hollow circle, m = d_i/d_o (reduces to 6(1+ν)/(7+6ν) for a solid one)
        m = di / do
        f = (1 + m * m) ** 2
        kappa = 6 * (1 + nu) * f / ((7 + 6 * nu) * f + (20 + 12 * nu) * m * m)
    E = mat.youngs_modulus
    G = E / (2 * (1 + nu))
    K = np.diag([E * area, kappa * G * area, kappa * G * area, G * J, E * I, E * I])
    rho = mat.density
    return dict(stiffness=K, damping=shaft.damping_beta * K, mass_per_length=rho * area,
                inertia=rho * np.diag([J, I, I]), area=area, I=I, kappa=kappa)


def node_positions(shaft: Shaft, required_z) -> np.ndarray:
    """Axial node positions [m]: ``shaft.n_elements`` elements with a node at every required position.

    The intervals between consecutive key points (shaft ends, segment steps, ``required_z``) receive
    elements in proportion to their length (at least one each) so that the total is ``n_elements``
    (or the number of intervals, if larger).
    """
    keys = {round(shaft.z_start, 12), round(shaft.z_end, 12)}
    for s in shaft.segments:
        keys.add(round(s.z_start, 12))
        keys.add(round(s.z_end, 12))
    for z in required_z:
        keys.add(round(float(z), 12))
    keys = np.array(sorted(keys))
    # merge keys closer than 1 µm
    k2 = [keys[0]]
    for z in keys[1:]:
        if z - k2[-1] > 1e-6:
            k2.append(z)
    keys = np.array(k2)
    lengths = np.diff(keys)
    n_int = len(lengths)
    n_total = max(shaft.n_elements, n_int)
    share = lengths / lengths.sum() * n_total
    counts = np.maximum(1, np.floor(share).astype(int))
    while counts.sum() < n_total:                      # largest remaining element length gets one more
        counts[np.argmax(lengths / counts)] += 1
    while counts.sum() > n_total:
        cand = np.where(counts > 1)[0]
        counts[cand[np.argmin(lengths[cand] / counts[cand])]] -= 1
    z = [keys[0]]
    for i in range(n_int):
        z.extend(np.linspace(keys[i], keys[i + 1], counts[i] + 1)[1:])
    return np.array(z)


def nearest_node(z_nodes: np.ndarray, z: float) -> int:
    """Index of the node at axial position ``z`` [m] (must be a node within 1 µm)."""
    i = int(np.argmin(np.abs(z_nodes - z)))
    if abs(z_nodes[i] - z) > 1e-6:
        raise ValueError(f"no shaft node at z = {z} m (nearest {z_nodes[i]} m)")
    return i
