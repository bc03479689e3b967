"""Gear attachment over the face width (GearOnShaft.attachment, hub_diameter) in the shared shaft sections.

References: an exact rigid (RBE2) constraint written here as a coordinate transformation of the linear FE model
(independent of the penalty tie under test), the min–max theorem (a stiffer structure of equal mass has no lower
eigenfrequency), static equilibrium of the output shaft (ΣF = T / (r_b2 cos β_b)), and the annulus mass of a hub.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg as sla

from gearbox_mbs.catalog.gearboxes import seed002_gearbox as seed
from gearbox_mbs.catalog.scenarios import baseline
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.blas import serial_blas
from gearbox_mbs.fem.shaft_fe import NODE_DOF, PHI, TX, TY, UX, UY
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.inputs.train import GearOnShaft
from gearbox_mbs.mbs.builder import drive_gains, train_layout
from gearbox_mbs.mbs.linear_model import assemble_linear_model
from gearbox_mbs.simulation import Simulation

GEARS = ("pinion", "gear")


def seed_train(attachment="node", hub=None, **kw):
    """The seed gearbox (20/20 shaft elements, 6 slices) with every gear attached as ``attachment``; ``hub``:
    gear → hub diameter [m]."""
    train = seed.gearbox(input_elements=20, output_elements=20, slices_per_half=6, friction=0.0, **kw)
    for g in GEARS:
        train = train.replace_item("gears", g, attachment=attachment, hub_diameter=(hub or {}).get(g))
    return train


def same_layout(attachment):
    """A train whose nodes include the face edges for either attachment (a hub no thicker than the shaft
    changes no section, only adds those nodes)."""
    return seed_train(attachment, hub={"pinion": 0.50, "gear": 0.52})


def linear_matrices(train):
    """Physical M, K of the linear formulation with the mean slice stiffness of every half-mesh added."""
    model = assemble_linear_model(train, baseline.scenario("test"), compiled=False, cutoff_hz=None)
    K = model.K.toarray()
    for hm in model.half_meshes:
        kbar = hm.law.stiffness.table[:-1].mean(0)
        idx = np.concatenate([model.block(hm.node1), model.block(hm.node2)])
        K[np.ix_(idx, idx)] += hm.law.B.T @ (kbar[:, None] * hm.law.B)
    return model, model.M.toarray(), K


def rbe2_transformation(model, train):
    """w = T v: the shaft nodes under each half's face width follow the half's centre node rigidly."""
    n = model.n
    slave = {}
    for g in train.gears:
        for lab, half, zc in g.halves:
            shaft, i_m = model.layout.gear_half_nodes[(g.name, lab)]
            z = model.layout.shaft_z[shaft]
            for i in np.nonzero(np.abs(z - zc) <= 0.5 * half.face_width + 1e-9)[0]:
                if i != i_m:
                    slave[(shaft, int(i))] = ((shaft, i_m), float(z[i] - z[i_m]))
    slave_rows = {model.offsets[k] + d for k in slave for d in range(NODE_DOF)}
    free = [r for r in range(n) if r not in slave_rows]
    col = {r: c for c, r in enumerate(free)}
    T = np.zeros((n, len(free)))
    for r in free:
        T[r, col[r]] = 1.0
    for key, (master, dz) in slave.items():
        o, om = model.offsets[key], model.offsets[master]
        for d in range(NODE_DOF):
            T[o + d, col[om + d]] = 1.0
        # u = u_m + θ × dz e_z: u_x += dz θ_y, u_y −= dz θ_x (shaft_fe tilt convention)
        T[o + UX, col[om + TY]] += dz
        T[o + UY, col[om + TX]] -= dz
    return T


def modes(M, K, n=14):
    with serial_blas():         # two BLAS threads on a loaded 2-core machine are ≈ 50× slower here
        lam, vec = sla.eigh(K, M, subset_by_index=[0, n - 1])
    return np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi), vec


def mesh_mode(M, K, K_nomesh, min_share=0.25):
    """Frequency [Hz] and mesh strain-energy share of the lowest mode that holds more than ``min_share`` of its
    strain energy in the meshes (the fundamental mesh mode)."""
    f, vec = modes(M, K)
    share = np.einsum("ij,ij->j", vec, (K - K_nomesh) @ vec) / np.einsum("ij,ij->j", vec, K @ vec)
    i = int(np.nonzero(share > min_share)[0][0])
    return f[i], share[i]


def test_attachment_is_validated():
    g = seed.gears()[0]
    with pytest.raises(ParameterError, match="attachment"):
        GearOnShaft("pinion", "input", g, attachment="glued")
    with pytest.raises(ParameterError, match="hub_diameter"):
        GearOnShaft("pinion", "input", g, hub_diameter=-0.1)


def test_face_tie_matches_an_exact_rigid_constraint_and_stiffens_the_mesh_mode():
    node_train, face_train = same_layout("node"), same_layout("face")
    mn, Mn, Kn = linear_matrices(node_train)
    mf, Mf, Kf = linear_matrices(face_train)
    assert Mf.shape == Mn.shape and np.allclose(Mf, Mn)            # same nodes, same mass
    Kn0 = mn.K.toarray()
    Kf0 = mf.K.toarray()
    T = rbe2_transformation(mn, node_train)
    f_node, _ = modes(Mn, Kn)
    f_face, _ = modes(Mf, Kf)
    f_rbe2, _ = modes(T.T @ Mn @ T, T.T @ Kn @ T)
    # min–max: the stiffened structure has no lower eigenfrequency (same mass)
    assert np.all(f_face >= f_node * (1 - 1e-9))
    # the penalty tie (factor 1000 on the section stiffness) is the exact RBE2 to 0.1 %
    np.testing.assert_allclose(f_face, f_rbe2, rtol=1e-3)
    # the fundamental mesh mode moves up (seed, 20/20 elements)
    fm_node, _ = mesh_mode(Mn, Kn, Kn0)
    fm_face, _ = mesh_mode(Mf, Kf, Kf0)
    assert fm_face > 1.02 * fm_node


def test_statics_unchanged_by_attachment_in_the_rigid_shaft_limit():
    """Static mesh force per half under the output torque: ΣF = T / (r_b2 cos β_b) (equilibrium of the output
    shaft) for either attachment; with rigid shafts both halves carry half and the attachment changes nothing."""
    stiff = replace(seed.STEEL, youngs_modulus=9.9e12)
    geo = pair_geometry(seed_train().gear_pair(seed_train().meshes[0]))
    T_out = 1e5
    F_expect = T_out / (geo.rb2 * math.cos(geo.beta_b))
    forces = {}
    for material, label in ((seed.STEEL, "steel"), (stiff, "rigid")):
        for att in ("node", "face"):
            train = seed_train(att, shaft_material=material)
            model, M, K = linear_matrices(train)
            f = np.zeros(model.n)
            for key, sign in zip(model.load_nodes, model.load_signs):
                f[model.offsets[key] + PHI] += sign * T_out
            with serial_blas():
                w = np.linalg.solve(K, f)
            per_half = []
            for hm in model.half_meshes:
                kbar = hm.law.stiffness.table[:-1].mean(0)
                wl = np.concatenate([w[model.block(hm.node1)], w[model.block(hm.node2)]])
                per_half.append(float(kbar @ (hm.law.B @ wl)))
            forces[(label, att)] = np.array(per_half)
            assert sum(per_half) == pytest.approx(F_expect, rel=1e-6)   # r_w2 cos α_wt = r_b2 to round-off
    for att in ("node", "face"):
        np.testing.assert_allclose(forces[("rigid", att)], 0.5 * F_expect, rtol=2e-3)
    np.testing.assert_allclose(forces[("rigid", "face")], forces[("rigid", "node")], rtol=1e-3)


def test_hub_adds_the_annulus_mass_of_the_gap_only():
    """A hub of diameter d_h over a herringbone gear adds ρ π/4 (d_h² − d_s²) × gap length to its shaft: under
    the faces the halves' annuli already hold that material."""
    d_h = 0.80
    base, hub = seed_train(), seed_train(hub={"gear": d_h})
    gap = 0.25                                                    # seed: 240 + 250 + 240 mm
    m0 = drive_gains(base, train_layout(base))["mass"]["output"]
    m1 = drive_gains(hub, train_layout(hub))["mass"]["output"]
    rho = seed.STEEL.density
    assert m1 - m0 == pytest.approx(rho * math.pi / 4 * (d_h**2 - 0.52**2) * gap, rel=1e-9)


@pytest.mark.slow       # two short Exudyn runs per formulation (≈ 15 s)
def test_face_attachment_runs_in_both_formulations_alike():
    """The two formulations (independent kinematics, shared sections) agree with the face tie, on the normal,
    total contact and friction force."""
    gb, sc = baseline.gearbox("test"), baseline.scenario("test")
    for g in GEARS:
        gb = gb.replace_item("gears", g, attachment="face")
    out = {f: Simulation(gb, sc, quiet=True, formulation=f).run() for f in ("linear", "nonlinear")}
    m = out["linear"].time >= sc.steady_window_start
    assert out["linear"].status == out["nonlinear"].status == "ok"
    assert set(out["linear"].channels) == set(out["nonlinear"].channels)
    for h in "LR":
        for ch in ("mesh_force", "contact_force"):
            a, b = (out[f][f"{ch}.pinion-gear.{h}"][m] for f in ("linear", "nonlinear"))
            assert abs(a.mean() - b.mean()) <= 1e-3 * abs(b.mean())
            assert abs(a.std() - b.std()) <= 0.02 * b.std()
        a, b = (out[f][f"friction_force.pinion-gear.{h}"][m] for f in ("linear", "nonlinear"))
        assert abs(a.std() - b.std()) <= 0.02 * b.std()
