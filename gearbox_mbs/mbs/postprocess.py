"""Result channels from the stored node coordinates of a run (pure numpy on the model's force laws)."""

from __future__ import annotations

import numpy as np

from gearbox_mbs.contact.mesh_force import node_map

AXES = ("x", "y", "z")


def spin_rate(L, p_ref, q, q_t) -> np.ndarray:
    """Spin rate about z [rad/s] of a node over time from coordinates ``q`` (N, 7) [m, -] and velocities
    ``q_t`` (N, 7) [m/s, 1/s]; ``L`` the reference map of the node's reference Euler parameters ``p_ref`` [-]."""
    out = np.empty(len(q))
    for m in range(len(q)):
        _, _, G = node_map(L, p_ref + q[m, 3:7])
        out[m] = G[2] @ q_t[m, 3:7]
    return out


def add_mesh_channels(out: dict, hm, ch: dict) -> None:
    """The ``mesh_force*`` (normal force), ``friction_force``, ``contact_force``, ``dte`` and
    ``contact_fraction`` channels of half-mesh ``hm`` from its law's
    :meth:`~gearbox_mbs.contact.mesh_force.SlicedHalfMesh.channels` output ``ch``."""
    key = f"{hm.pair}.{hm.half}"
    out[f"mesh_force.{key}"] = ch["force"]
    out[f"friction_force.{key}"] = ch["friction"]
    out[f"contact_force.{key}"] = ch["contact_force"]
    for k, ax in enumerate(AXES):
        out[f"mesh_force_{ax}.{key}"] = ch["force_vec"][:, k]
    out[f"dte.{key}"] = ch["dte"]
    out[f"contact_fraction.{key}"] = ch["contact_fraction"]


def speed_nodes(model) -> dict:
    """shaft → the (shaft, node index) whose spin gives ``speed.<shaft>``: the drive node, a load node, or
    a gear-half node (both formulations)."""
    load_keys = {k[0]: k for k in model.load_nodes}
    out = {}
    for sh in model.train.shafts:
        if sh.name == model.drive_node[0]:
            out[sh.name] = model.drive_node
        elif sh.name in load_keys:
            out[sh.name] = load_keys[sh.name]
        else:
            out[sh.name] = next(v for k, v in model.gear_half_nodes.items() if v[0] == sh.name)
    return out


def add_load_and_centre_channels(out: dict, model, t, centre) -> None:
    """``torque.<load shaft>`` (the prescribed load torques) and ``centre.<gear>.<half>.<axis>`` from
    ``centre(key) -> (N, 3)`` gear-centre displacements [m]."""
    sc = model.scenario
    for key, sign in zip(model.load_nodes, model.load_signs):
        if key[0] != model.drive_node[0]:
            out[f"torque.{key[0]}"] = np.array([sign * sc.load_torque(tt) for tt in t])
    for (gear, half), key in model.gear_half_nodes.items():
        u = centre(key)
        for k, ax in enumerate(AXES):
            out[f"centre.{gear}.{half}.{ax}"] = u[:, k]


def channels(model, raw: dict) -> dict:
    """Channels of the results-file contract (docs/architecture.md) from the raw output of :func:`solve.integrate`."""
    t = raw["time"]
    nodes = raw["nodes"]
    out = {}
    for hm in model.half_meshes:
        q1, qt1 = nodes[hm.node1]
        q2, qt2 = nodes[hm.node2]
        Q = np.hstack([q1, q2])
        Qt = np.hstack([qt1, qt2])
        add_mesh_channels(out, hm, hm.law.channels(t, Q, Qt))
    for name, F in raw["bearing_force"].items():
        for k, ax in enumerate(AXES):
            out[f"bearing_force.{name}.{ax}"] = F[:, k]
    drive = model.drive
    for shaft, key in speed_nodes(model).items():
        q, qt = nodes[key]
        out[f"speed.{shaft}"] = spin_rate(drive.L, drive.p_ref, q, qt)
    qd, qtd = nodes[model.drive_node]
    out[f"torque.{model.drive_node[0]}"] = np.array([drive.torque(tt, qd[m], qtd[m]) for m, tt in enumerate(t)])
    add_load_and_centre_channels(out, model, t, lambda key: nodes[key][0][:, :3])
    if model.housing is not None and getattr(model.housing, "sensors", None):
        hc = model.housing.channels()
        n = len(t)
        for k, v in hc.items():
            if k != "time":
                out[k] = np.asarray(v)[:n]
    return out
