"""Sliced helical half-mesh force law: slice deflections, forces and analytic Jacobians (pure numpy).

One helix half of a gear pair is cut into ``S`` thin slices along the face width. Slice ``j`` is a
spring along the 3-D tooth normal ``n`` of that half at a contact point fixed in space (on the line of
action, in the plane of the slice), *not* a spring between body-fixed points: the gears spin.

Kinematics (Velex & Maatar 1996, JSV 191, 629–660; notes/mesh-element.md). Each gear half is a rigid
body described by its node coordinates ``q_i = [u_x, u_y, u_z, Δp_0..Δp_3]`` (displacement and Euler
parameter change, Exudyn ``NodeRigidBodyEP`` convention, ``p = p_ref + Δp``). From them the *small-motion
vector* ``w_i = [u_x, u_y, u_z, θ_x, θ_y, ε]`` is formed: global tilts ``θ_x, θ_y`` of the gear axis and
the spin deviation ``ε = φ − φ_nom(t)`` from the nominal (kinematic) spin angle. The slice compression
is linear in ``w``::

    δ_j = B1_j · w_1 + B2_j · w_2 − g_j(φ_1, φ_2),
    B1_j = [n, r1_j × n],   B2_j = −[n, r2_j × n],

with ``r_ij`` from the centre of half ``i`` to the contact point of slice ``j`` (the pitch point of the slice,
or with ``contact_position`` its load-weighted position s̄_j(φ1) along the transverse line of action, which
changes only the tilt entries by s̄_j (t × n)); the spin entries are
``±(r × n)_z = r_b cos β_b`` (exact for involute helicoids), so the nominal spins cancel exactly when
``φ_nom2 = −φ_nom1 · r_b1/r_b2``. The back flank uses the mirrored line of action (normal ``n_b``: the
centre-line component of ``n`` reversed) and the same slice stiffness.

Force law per slice (drive flank ``δ_j > 0``; back flank ``δ^b_j < −2 b_n``; free in between)::

    F_j = max(0, k_j(φ_1) δ_j + c_j δ̇_j)                (drive flank: a slice never pulls)
    F_j = min(0, k_j(φ_1) (δ^b_j + 2 b_n) + c_j δ̇^b_j)  (back flank, F_j < 0 when pressed)
    δ_j = x_j − g_j,   δ^b_j = x^b_j + g^b_j      (x = rigid approach B·w; gaps of each flank)
    c_j = c_ratio · k_j(φ_1)   (mesh damping proportional to slice stiffness; zero out of contact)

Optional Coulomb friction (drive flank only) acts along ``w_s = e_z × t`` at the tooth contact points
``s_k`` (distance from the pitch point along the transverse line of action), its sign smoothed through
the pitch point by ``tanh(s_k / s_eps)``; load shared equally among the teeth of a slice in contact. Its
moments on each half: about the axis (arm of the pitch point plus ``s_k``) and the tilting moment
``ζ_j e_z × F_fric`` of slice ``j`` at its axial position ``ζ_j``.

Generalised forces are ``Q_q = A(q)ᵀ Q_w`` with ``A = ∂w/∂q`` (Euler-parameter map with exact Hessian),
and the Jacobians returned are derivatives of ``−Q`` (Exudyn's left-hand-side convention). The only
approximation in the Jacobian: second derivatives of the gap functions are neglected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

TWO_PI = 2.0 * np.pi

#: stiffness(phi1 [rad]) -> (k [N/m] (S,), dk/dphi1 [N/m/rad] (S,))
StiffnessFn = Callable[[float], tuple[np.ndarray, np.ndarray]]
#: gap(phi1 [rad], phi2 [rad]) -> (g, dg/dphi1, dg/dphi2[, g_back, dg_back/dphi1, dg_back/dphi2]) [m, m/rad], (S,)
#: each; drive flank δ = x − g, back flank δ_b = x_b + 2 b_n + g_back (gearbox_mbs.geometry.deviations
#: convention); without the back-flank triple g_back = −g, which is exact for spin, tangential and axial
#: rigid offsets but not for a radial one (along the centre line n_b·E = −n·E + 2 cos β_b sin α_wt E·e_c):
#: pass the back-flank triple for eccentricities and tilts. A gap function may carry ``gap.many(phi1, phi2)``:
#: the same at N states, angles (N,) → arrays (N, S) (used for the channels of a whole record), and
#: ``gap.coefficients``: (2, 5, S) harmonics of the spin angles or None (the linear formulation's kernel evaluates
#: them itself; :func:`gearbox_mbs.geometry.deviations.mounting_gap_coefficients`)
GapFn = Callable[[float, float], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _both_flanks(gv) -> tuple:
    """The six gap arrays of a :data:`GapFn` result: its drive- and back-flank triples, or g_back = −g for a
    drive-flank-only triple."""
    if len(gv) == 3:
        return (*gv, *(-g for g in gv))
    return tuple(gv)


# --------------------------------------------------------------------------------------------------
# Euler parameters → small-motion vector
# --------------------------------------------------------------------------------------------------

def quat_right_matrix(b) -> np.ndarray:
    """Matrix ``M`` with ``p ⊗ b = M p`` (Hamilton product, scalar first)."""
    b0, b1, b2, b3 = b
    return np.array([[b0, -b1, -b2, -b3],
                     [b1, b0, b3, -b2],
                     [b2, -b3, b0, b1],
                     [b3, b2, -b1, b0]], dtype=float)


def reference_map(p_ref) -> np.ndarray:
    """4×4 matrix ``L`` mapping Euler parameters ``p`` to ``p' = p ⊗ conj(p_ref)`` (rotation relative to
    the reference orientation, expressed in the global frame: ``R(p') = R(p) R(p_ref)ᵀ``)."""
    p_ref = np.asarray(p_ref, float)
    return quat_right_matrix([p_ref[0], -p_ref[1], -p_ref[2], -p_ref[3]])


_H_TX = 2.0 * np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, -1], [0, 0, -1, 0]], float)
_H_TY = 2.0 * np.array([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]], float)


def tilt_spin(a):
    """Global tilts and spin angle of a rotation given by Euler parameters ``a`` relative to the reference.

    Parameters
    ----------
    a : (4,) or (N, 4) array — Euler parameters ``p'`` of the rotation relative to the reference [-]

    Returns
    -------
    theta_x, theta_y : tilt of the gear axis ``R e_z`` about global x, y [rad] (``θ_x = −a_y, θ_y = a_x``)
    phi : spin angle ``2 atan2(a3, a0)`` in (−2π, 2π] [rad] (exact for a pure spin; error O(θ²))
    grad : (..., 3, 4) gradient of (θ_x, θ_y, φ) with respect to ``a``
    """
    a = np.asarray(a, float)
    a0, a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    tx = 2.0 * (a0 * a1 - a2 * a3)
    ty = 2.0 * (a1 * a3 + a0 * a2)
    phi = 2.0 * np.arctan2(a3, a0)
    rho = a0 * a0 + a3 * a3
    z = np.zeros_like(a0)
    grad = np.stack([
        np.stack([2 * a1, 2 * a0, -2 * a3, -2 * a2], -1),
        np.stack([2 * a2, 2 * a3, 2 * a0, 2 * a1], -1),
        np.stack([-2 * a3 / rho, z, z, 2 * a0 / rho], -1),
    ], -2)
    return tx, ty, phi, grad


def node_map(L, p):
    """Fast scalar version of :func:`tilt_spin` composed with the reference map.

    Returns ``a = L p`` (4,), the values (θ_x, θ_y, φ) and ``G = ∂(θ_x, θ_y, φ)/∂p`` (3×4).
    """
    a = L @ p
    a0, a1, a2, a3 = a.tolist()
    rho = a0 * a0 + a3 * a3
    vals = (2.0 * (a0 * a1 - a2 * a3), 2.0 * (a1 * a3 + a0 * a2), 2.0 * math.atan2(a3, a0))
    grad = np.array([[2 * a1, 2 * a0, -2 * a3, -2 * a2],
                     [2 * a2, 2 * a3, 2 * a0, 2 * a1],
                     [-2 * a3 / rho, 0.0, 0.0, 2 * a0 / rho]])
    return a, vals, grad @ L


def _spin_hessian(a) -> np.ndarray:
    a0, a3 = a[0], a[3]
    rho = a0 * a0 + a3 * a3
    h = np.zeros((4, 4))
    h[0, 0] = 4 * a0 * a3 / rho**2
    h[3, 3] = -h[0, 0]
    h[0, 3] = h[3, 0] = 2 * (a3 * a3 - a0 * a0) / rho**2
    return h


def wrap_angle(x: float) -> float:
    """Wrap an angle x [rad] to [−π, π) [rad] (scalar; used in the per-evaluation paths)."""
    return (x + math.pi) % TWO_PI - math.pi


# --------------------------------------------------------------------------------------------------
# Geometry of one half-mesh
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class HalfMeshGeometry:
    """Constant geometric data of one helix half-mesh (global frame, reference configuration).

    Attributes
    ----------
    normal : (3,) unit tooth normal ``n`` (direction of the force of gear 1 on gear 2, drive flank) [-]
    normal_back : (3,) unit normal of the back flank ``n_b`` [-]
    r1, r2 : (S, 3) vectors from the centre of half 1 / half 2 to the slice contact points [m]
    friction_dir : (3,) unit sliding direction ``w_s = e_z × t`` in the transverse plane [-]
    friction_arm1, friction_arm2 : ``((P − C_i) × w_s)_z`` [m]
    s_start, s_end : start/end of the active line of action, measured from the pitch point [m]
    p_bt : transverse base pitch [m]
    phase : (S,) mesh phase of each slice at ``φ_1 = 0`` [mesh cycles] (for friction tooth positions)
    teeth1 : teeth of gear 1 (mesh cycles per revolution) [-]
    """

    normal: np.ndarray
    normal_back: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    friction_dir: np.ndarray = field(default_factory=lambda: np.zeros(3))
    friction_arm1: float = 0.0
    friction_arm2: float = 0.0
    s_start: float = 0.0
    s_end: float = 0.0
    p_bt: float = 1.0
    phase: np.ndarray | None = None
    teeth1: int = 1

    @property
    def n_slices(self) -> int:
        return self.r1.shape[0]

    def rows(self, back: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``B1 (S,6)``, ``B2 (S,6)`` of ``∂δ_j/∂w_1``, ``∂δ_j/∂w_2`` (spin entries = ±(r × n)_z)."""
        n = self.normal_back if back else self.normal
        S = self.n_slices
        b1 = np.empty((S, 6))
        b2 = np.empty((S, 6))
        b1[:, :3] = n
        b1[:, 3:] = np.cross(self.r1, n)
        b2[:, :3] = -n
        b2[:, 3:] = -np.cross(self.r2, n)
        return b1, b2


def half_mesh_geometry(center1, center2, axis_sign: int, alpha_wt: float, beta_b: float, hand: int,
                       r_w1: float, zeta, *, ra1: float | None = None, ra2: float | None = None,
                       rb1: float | None = None, rb2: float | None = None, r_w2: float | None = None,
                       p_bt: float = 1.0, phase=None, teeth1: int = 1) -> HalfMeshGeometry:
    """Build the geometry of an external half-mesh from the gear centres and the involute data.

    Parameters
    ----------
    center1, center2 : (3,) centres of the two halves (same z) [m]
    axis_sign : +1 if gear 1 drives with positive spin about +z, −1 for the opposite sense [-]
    alpha_wt : working transverse pressure angle [rad]
    beta_b : base helix angle [rad]
    hand : axial sign s of the tooth normal n = cos β_b t + s sin β_b e_z [-] (not the helix hand: for a
        gear-1 half of hand h, s = −h · axis_sign, see :func:`gearbox_mbs.geometry.slices.normal_sign`)
    r_w1 : working pitch radius of gear 1 [m] (pitch point at ``C1 + r_w1 e_c``)
    zeta : (S,) axial slice positions from the half's centre [m]
    ra1, ra2, rb1, rb2, r_w2 : tip, base and working radii [m] (only for the friction path of contact)
    p_bt : transverse base pitch [m]; phase : (S,) slice mesh phase at φ1 = 0 [cycles]
    teeth1 : number of teeth of gear 1 [-]
    """
    c1 = np.asarray(center1, float)
    c2 = np.asarray(center2, float)
    ez = np.array([0.0, 0.0, 1.0])
    d = c2 - c1
    d[2] = 0.0
    a = np.linalg.norm(d)
    ec = d / a
    et = np.cross(ez, ec) * axis_sign
    t = np.sin(alpha_wt) * ec + np.cos(alpha_wt) * et
    tb = -np.sin(alpha_wt) * ec + np.cos(alpha_wt) * et
    s = float(hand)
    n = np.cos(beta_b) * t + s * np.sin(beta_b) * ez
    nb = np.cos(beta_b) * tb + s * np.sin(beta_b) * ez
    zeta = np.asarray(zeta, float)
    P = c1 + r_w1 * ec
    r1 = (P - c1)[None, :] + zeta[:, None] * ez
    r2 = (P - c2)[None, :] + zeta[:, None] * ez
    ws = np.cross(ez, t)
    arm1 = float(np.cross(P - c1, ws)[2])
    arm2 = float(np.cross(P - c2, ws)[2])
    if r_w2 is None:
        r_w2 = a - r_w1
    if ra1 is not None and rb1 is not None and ra2 is not None and rb2 is not None:
        s_end = np.sqrt(ra1**2 - rb1**2) - r_w1 * np.sin(alpha_wt)
        s_start = -(np.sqrt(ra2**2 - rb2**2) - r_w2 * np.sin(alpha_wt))
    else:
        s_start, s_end = -0.5 * p_bt, 0.5 * p_bt
    ph = np.zeros(zeta.shape) if phase is None else np.asarray(phase, float)
    return HalfMeshGeometry(n, nb, r1, r2, ws, arm1, arm2, float(s_start), float(s_end), float(p_bt),
                            ph, int(teeth1))


# --------------------------------------------------------------------------------------------------
# The force law
# --------------------------------------------------------------------------------------------------

@dataclass
class SlicedHalfMesh:
    """Force law of one helix half-mesh on the 14 node coordinates of its two gear halves.

    Parameters
    ----------
    geometry : :class:`HalfMeshGeometry`
    stiffness : callable ``phi1 [rad] -> (k (S,) [N/m], dk/dphi1 (S,) [N/m/rad])``
    gap : callable ``(phi1, phi2) [rad] -> (g, dg/dphi1, dg/dphi2)`` [m, m/rad] or None (perfect gears)
    p_ref1, p_ref2 : (4,) reference Euler parameters of the two nodes [-]
    nominal : callable ``t [s] -> (phi_nom1, phi_nom2, omega_nom1, omega_nom2)`` [rad, rad/s]
    damping_ratio_coef : ``c_ratio`` with ``c_j = c_ratio k_j`` [s]
    half_backlash : half the normal backlash ``b_n`` [m] (back flank in contact for δ^b < −2 b_n)
    mu : Coulomb friction coefficient [-] (0 = off)
    s_eps : smoothing length of the friction sign through the pitch point [m]
    spin_sign : sign of the spin of gear 1 (sliding direction) [-]
    compiled : evaluate ``force``/``jacobian`` with the numba kernel :mod:`gearbox_mbs.contact.mesh_kernel`
        (same arithmetic; needs a :class:`TabulatedStiffness`)
    jacobian_assumes_contact : :meth:`jacobian` / :meth:`jacobian_small` treat every slice as in contact on
        the flank that carries the load (with no load yet: the drive flanks, the back flanks if ``coast``) — a
        Newton iteration matrix for modified Newton that already holds the mesh stiffness before the load builds
        up and stays right in coast (the forces are exact either way)
    coast : the scenario loads the back flanks (load torque < 0)
    contact_position : ``None`` (every drive-flank slice acts at its pitch point) or a :class:`TabulatedStiffness`
        of the slices' load-weighted contact positions s̄_j(φ1) [m] along the transverse line of action from the
        pitch point (same mesh cycles per rad as ``stiffness``): the drive-flank contact point of slice j is then
        P + s̄_j t + ζ_j e_z, which changes only the tilt entries of its row by s̄_j (t × n) (the spin entries
        ±r_b cos β_b stay exact); the back flank stays at the pitch point
    """

    geometry: HalfMeshGeometry
    stiffness: StiffnessFn
    gap: GapFn | None
    p_ref1: np.ndarray
    p_ref2: np.ndarray
    nominal: Callable[[float], tuple[float, float, float, float]]
    damping_ratio_coef: float = 0.0
    half_backlash: float = 1e-4
    mu: float = 0.0
    s_eps: float = 1e-4
    spin_sign: float = 1.0
    compiled: bool = False
    jacobian_assumes_contact: bool = False
    coast: bool = False
    contact_position: "TabulatedStiffness | None" = None

    def __post_init__(self):
        self.L1 = reference_map(self.p_ref1)
        self.L2 = reference_map(self.p_ref2)
        self.B = np.hstack(self.geometry.rows(False))     # (S, 12) [B1 | B2], C-contiguous (numba kernel)
        self.Bb = np.hstack(self.geometry.rows(True))     # back flank
        g = self.geometry
        # change of a drive-flank row per metre of contact position along t: [0, t × n | 0, −t × n]
        t_n = np.cross(np.cross(g.friction_dir, [0.0, 0.0, 1.0]), g.normal)
        self._dB = np.zeros(12)
        self._dB[3:5] = t_n[:2]
        self._dB[9:11] = -t_n[:2]
        cp = self.contact_position
        if cp is not None and (not isinstance(cp, TabulatedStiffness) or cp.table.shape[1] != g.n_slices):
            raise ValueError("contact_position must be a TabulatedStiffness with one column per slice")
        # the kernels read a table always (zeros: the pitch point)
        self._pos_table = cp if cp is not None else TabulatedStiffness(np.zeros((2, g.n_slices)), 1.0)
        self._bf = np.zeros(12)
        self._bf[0:3] = -g.friction_dir
        self._bf[5] = -g.friction_arm1
        self._bf[6:9] = g.friction_dir
        self._bf[11] = g.friction_arm2
        self._bh = np.zeros(12)
        self._bh[5] = -1.0
        self._bh[11] = 1.0
        # tilting moments of the friction force at the slices' axial positions ζ_j: on half 2
        # ζ e_z × (F w_s) = −ζ F t (t = w_s × e_z the transverse line of action), on half 1 the opposite
        self._zeta = np.ascontiguousarray(g.r1[:, 2], float)
        t_tr = np.cross(g.friction_dir, [0.0, 0.0, 1.0])
        self._bt = np.zeros(12)
        self._bt[3:5] = t_tr[:2]
        self._bt[9:11] = -t_tr[:2]
        n_teeth = int(np.ceil((g.s_end - g.s_start) / g.p_bt)) + 1
        self._kk = np.arange(n_teeth)
        # constants of the fast path
        self._HX = [L.T @ _H_TX @ L for L in (self.L1, self.L2)]
        self._HY = [L.T @ _H_TY @ L for L in (self.L1, self.L2)]
        self._fric_table = None
        if self.mu:
            self._fric_table = self._tabulate_friction()
        self._zeros = np.zeros(self.geometry.n_slices)
        if self.compiled and not isinstance(self.stiffness, TabulatedStiffness):
            raise ValueError("compiled=True needs a TabulatedStiffness stiffness function")
        if cp is not None and isinstance(self.stiffness, TabulatedStiffness) and cp.cpr != self.stiffness.cpr:
            raise ValueError("contact_position must have the stiffness table's mesh cycles per rad")

    # --- kinematics -------------------------------------------------------------------------------
    def small_motion(self, q, q_t, t):
        """Small-motion vectors and their maps for coordinates ``q, q_t`` (14,) at time ``t`` [s].

        Returns ``w (12,)``, ``w_t (12,)``, ``A (12, 14)``, ``phi (2,)`` actual spin angles [rad],
        ``omega (2,)`` actual spin rates [rad/s], and the two 4-vectors ``a_i`` (for Hessians).
        """
        pn1, pn2, on1, on2 = self.nominal(t)
        A = np.zeros((12, 14))
        w = np.empty(12)
        w_t = np.empty(12)
        phis = np.empty(2)
        a_list = []
        for i, (L, pref, pn) in enumerate(((self.L1, self.p_ref1, pn1), (self.L2, self.p_ref2, pn2))):
            o = 7 * i
            a, (tx, ty, phi), G = node_map(L, pref + q[o + 3:o + 7])
            e = wrap_angle(phi - pn)
            r = 6 * i
            w[r:r + 3] = q[o:o + 3]
            w[r + 3] = tx
            w[r + 4] = ty
            w[r + 5] = e
            w_t[r:r + 3] = q_t[o:o + 3]
            w_t[r + 3:r + 6] = G @ q_t[o + 3:o + 7]
            phis[i] = pn + e
            A[r, o] = A[r + 1, o + 1] = A[r + 2, o + 2] = 1.0
            A[r + 3:r + 6, o + 3:o + 7] = G
            a_list.append(a)
        omega = np.array([on1 + w_t[5], on2 + w_t[11]])
        return w, w_t, A, phis, omega, a_list

    def _hessian_contract(self, a_list, vec12) -> np.ndarray:
        """``Σ_r vec12_r ∂²w_r/∂q²`` (14×14) for the nonlinear rows (tilts and spin) of ``w``."""
        H = np.zeros((14, 14))
        for i, (L, a) in enumerate(zip((self.L1, self.L2), a_list)):
            v = vec12[6 * i + 3:6 * i + 6]
            h = v[0] * _H_TX + v[1] * _H_TY + v[2] * _spin_hessian(a)
            o = 7 * i + 3
            H[o:o + 4, o:o + 4] = L.T @ h @ L
        return H

    # --- slices -----------------------------------------------------------------------------------
    def _rows(self, phi1):
        """Drive-flank rows at the pinion angle φ1 [rad] (S, 12), the contact positions s̄ (S,) [m] and
        ds̄/dφ1 (S,) [m/rad] (pitch point: the constant rows and zeros)."""
        if self.contact_position is None:
            z = self._zeros
            return self.B, z, z
        sb, dsb = self.contact_position(phi1)
        return self.B + sb[:, None] * self._dB[None, :], sb, dsb

    def _gaps(self, phi1, phi2):
        """``(g, dg/dφ1, dg/dφ2, g_back, dg_back/dφ1, dg_back/dφ2)`` [m, m/rad] at the spin angles φ1, φ2
        [rad]: zeros for perfect gears; a drive-flank-only gap gives g_back = −g (see :data:`GapFn`)."""
        if self.gap is None:
            z = self._zeros
            return z, z, z, z, z, z
        return _both_flanks(self.gap(phi1, phi2))

    def slices(self, w, w_t, phis, omega):
        """Per-slice state: deflections, contact masks, forces and the pieces of their derivatives."""
        k, dk = self.stiffness(phis[0])
        g, dg1, dg2, gb, dgb1, dgb2 = self._gaps(phis[0], phis[1])
        Brow, sb, dsb = self._rows(phis[0])
        # effective rows including the gap's angle dependence (spin entries 5 and 11)
        B = Brow.copy()
        Bb = self.Bb.copy()
        B[:, 5] -= dg1
        B[:, 11] -= dg2
        Bb[:, 5] += dgb1
        Bb[:, 11] += dgb2
        d = Brow @ w - g
        db = self.Bb @ w + gb + 2.0 * self.half_backlash
        # relative normal velocity: rows · w_t plus the gap's rate at the nominal spin rates
        on1, on2 = omega[0] - w_t[5], omega[1] - w_t[11]
        d_t = B @ w_t - (dg1 * on1 + dg2 * on2)
        db_t = Bb @ w_t + (dgb1 * on1 + dgb2 * on2)
        cr = self.damping_ratio_coef
        drive = (d > 0.0) & (d + cr * d_t > 0.0)          # in contact and pressing (a slice never pulls)
        back = (db < 0.0) & (db + cr * db_t < 0.0)
        c = cr * k
        F = np.where(drive, k * d + c * d_t, 0.0) + np.where(back, k * db + c * db_t, 0.0)
        return dict(k=k, dk=dk, g=g, B=B, Bb=Bb, d=d, db=db, d_t=d_t, db_t=db_t, drive=drive, back=back,
                    c=c, F=F, dg1=dg1, dg2=dg2, Brow=Brow, dsb=dsb, dBw=float(self._dB @ w),
                    dBwt=float(self._dB @ w_t))

    def _friction(self, phi1, drive, derivative: bool = False):
        """Friction weights per slice: ``f_j = Σ_k ω_k σ_k``, ``h_j = Σ_k ω_k σ_k s_k`` (drive flank),
        and with ``derivative`` also ``df_j/dφ1``, ``dh_j/dφ1`` (the contact points move by
        ``ds/dφ1 = p_bt z1 / 2π = r_b1``)."""
        g = self.geometry
        cyc = (phi1 * g.teeth1 / TWO_PI + g.phase) % 1.0                  # (S,)
        s = g.s_start + (cyc[:, None] + self._kk[None, :]) * g.p_bt          # (S, K)
        inside = s <= g.s_end
        cnt = np.maximum(inside.sum(axis=1), 1)
        th = np.tanh(s / self.s_eps)
        sig = th * inside * self.spin_sign
        f = np.where(drive, sig.sum(axis=1) / cnt, 0.0)
        h = np.where(drive, (sig * s).sum(axis=1) / cnt, 0.0)
        if not derivative:
            return f, h
        ds = g.p_bt * g.teeth1 / TWO_PI
        dsig = (1.0 - th * th) / self.s_eps * inside * self.spin_sign
        df = np.where(drive, dsig.sum(axis=1) / cnt * ds, 0.0)
        dh = np.where(drive, (dsig * s + sig).sum(axis=1) / cnt * ds, 0.0)
        return f, h, df, dh

    # --- public -----------------------------------------------------------------------------------
    def force_reference(self, t, q, q_t) -> np.ndarray:
        """Generalised force (14,) via :meth:`slices` (reference path used by :meth:`channels`)."""
        w, w_t, A, phis, omega, a_list = self.small_motion(q, q_t, t)
        st = self.slices(w, w_t, phis, omega)
        Qw = self._qw(st, phis)
        return A.T @ Qw

    def _qw(self, st, phis):
        F = st["F"]
        drv, bck = st["drive"], st["back"]
        Fd = np.where(drv, F, 0.0)
        Fb = np.where(bck, F, 0.0)
        Qw = -(Fd @ st["Brow"] + Fb @ self.Bb)
        if self.mu:
            f, h = self._friction(phis[0], drv)
            Qw += self.mu * ((Fd * f).sum() * self._bf + (Fd * h).sum() * self._bh
                             + (Fd * f * self._zeta).sum() * self._bt)
        return Qw

    def jacobian_reference(self, t, q, q_t, f_q: float = 1.0, f_qt: float = 0.0) -> np.ndarray:
        """Reference (slow) Jacobian, see :meth:`jacobian`."""
        w, w_t, A, phis, omega, a_list = self.small_motion(q, q_t, t)
        st = self.slices(w, w_t, phis, omega)
        Qw = self._qw(st, phis)
        k, dk, c = st["k"], st["dk"], st["c"]
        cr = self.damping_ratio_coef
        drv, bck = st["drive"], st["back"]
        # dF_j/dw and dF_j/dw_t (S, 12), drive and back parts
        Kd = np.where(drv, k, 0.0)
        Kb = np.where(bck, k, 0.0)
        Cd = np.where(drv, c, 0.0)
        Cb = np.where(bck, c, 0.0)
        dF_dw = Kd[:, None] * st["B"] + Kb[:, None] * st["Bb"]
        # the slice stiffness/damping depend on φ1 = φ_nom1 + w[5]
        dF_dw[:, 5] += np.where(drv, dk * (st["d"] + cr * st["d_t"]), 0.0) \
            + np.where(bck, dk * (st["db"] + cr * st["db_t"]), 0.0)
        # the drive-flank rows move with the contact position s̄(φ1)
        dF_dw[:, 5] += Kd * st["dsb"] * (st["dBw"] + cr * st["dBwt"])
        dF_dwt = Cd[:, None] * st["B"] + Cb[:, None] * st["Bb"]
        Bsel = np.where(drv[:, None], st["Brow"], 0.0)
        Bbsel = np.where(bck[:, None], self.Bb, 0.0)
        # ∂Q_w/∂w  (12×12) and ∂Q_w/∂w_t
        dQ_dw = -(Bsel.T @ np.where(drv[:, None], dF_dw, 0.0) + Bbsel.T @ np.where(bck[:, None], dF_dw, 0.0))
        dQ_dwt = -(Bsel.T @ np.where(drv[:, None], dF_dwt, 0.0) + Bbsel.T @ np.where(bck[:, None], dF_dwt, 0.0))
        dQ_dw[:, 5] -= (np.where(drv, st["F"], 0.0) * st["dsb"]).sum() * self._dB
        if self.mu:
            f, h, df, dh = self._friction(phis[0], drv, derivative=True)
            Fd = np.where(drv, st["F"], 0.0)
            z = self._zeta
            rowF = (f[:, None] * np.where(drv[:, None], dF_dw, 0.0)).sum(0)
            rowH = (h[:, None] * np.where(drv[:, None], dF_dw, 0.0)).sum(0)
            rowT = ((f * z)[:, None] * np.where(drv[:, None], dF_dw, 0.0)).sum(0)
            rowF[5] += Fd @ df
            rowH[5] += Fd @ dh
            rowT[5] += Fd @ (df * z)
            dQ_dw += self.mu * (np.outer(self._bf, rowF) + np.outer(self._bh, rowH) + np.outer(self._bt, rowT))
            rowF = (f[:, None] * np.where(drv[:, None], dF_dwt, 0.0)).sum(0)
            rowH = (h[:, None] * np.where(drv[:, None], dF_dwt, 0.0)).sum(0)
            rowT = ((f * z)[:, None] * np.where(drv[:, None], dF_dwt, 0.0)).sum(0)
            dQ_dwt += self.mu * (np.outer(self._bf, rowF) + np.outer(self._bh, rowH) + np.outer(self._bt, rowT))
        # chain rule: Q_q = Aᵀ Q_w(w(q), A q_t)
        Jq = A.T @ dQ_dw @ A + self._hessian_contract(a_list, Qw)
        Jwt = A.T @ dQ_dwt
        # w_t = A(q) q_t depends on q through the Hessian of w
        qt_terms = np.zeros((12, 14))
        for i, (L, a) in enumerate(zip((self.L1, self.L2), a_list)):
            o = 7 * i + 3
            qt4 = q_t[o:o + 4]
            for r, h in enumerate((_H_TX, _H_TY, _spin_hessian(a))):
                qt_terms[6 * i + 3 + r, o:o + 4] = (L.T @ h @ L) @ qt4
        Jq = Jq + Jwt @ qt_terms
        Jqt = Jwt @ A
        return -(f_q * Jq + f_qt * Jqt)

    # --- fast path (used by Exudyn) --------------------------------------------------------------
    def _tabulate_friction(self, n_table: int = 2048) -> "TabulatedStiffness":
        """Friction weights f_j, h_j, f_j ζ_j over one mesh cycle (periodic, interpolated like the stiffness)."""
        g = self.geometry
        cpr = g.teeth1 / TWO_PI
        ph = np.arange(n_table) / n_table
        rows = []
        on = np.ones(g.n_slices, bool)
        for x in ph:
            f, h = self._friction(x / cpr, on)
            rows.append(np.concatenate([f, h, f * self._zeta]))
        return TabulatedStiffness(np.array(rows), cpr)

    def _spin_angles(self, q, pn1: float, pn2: float) -> tuple[float, float]:
        """Actual spin angles φ1, φ2 [rad] (nominal pn1, pn2 [rad] + wrapped deviation) from ``q`` (14,),
        the same values as :meth:`_state` without the tilts and gradients."""
        a1 = self.L1 @ (self.p_ref1 + q[3:7])
        a2 = self.L2 @ (self.p_ref2 + q[10:14])
        return (pn1 + wrap_angle(2.0 * math.atan2(a1[3], a1[0]) - pn1),
                pn2 + wrap_angle(2.0 * math.atan2(a2[3], a2[0]) - pn2))

    def _state(self, t, q, q_t):
        pn1, pn2, on1, on2 = self.nominal(t)
        a1, v1, G1 = node_map(self.L1, self.p_ref1 + q[3:7])
        a2, v2, G2 = node_map(self.L2, self.p_ref2 + q[10:14])
        e1 = wrap_angle(v1[2] - pn1)
        e2 = wrap_angle(v2[2] - pn2)
        w = np.array([q[0], q[1], q[2], v1[0], v1[1], e1, q[7], q[8], q[9], v2[0], v2[1], e2])
        r1 = G1 @ q_t[3:7]
        r2 = G2 @ q_t[10:14]
        w_t = np.array([q_t[0], q_t[1], q_t[2], r1[0], r1[1], r1[2], q_t[7], q_t[8], q_t[9], r2[0], r2[1], r2[2]])
        return w, w_t, (G1, G2), (a1, a2), pn1 + e1, pn2 + e2, on1 + r1[2], on2 + r2[2]

    def _contact(self, w, w_t, phi1, phi2, om1, om2):
        k, dk = self.stiffness(phi1)
        g, dg1, dg2, gb, dgb1, dgb2 = self._gaps(phi1, phi2)
        Brow, sb, dsb = self._rows(phi1)
        d = Brow @ w - g
        db = self.Bb @ w + gb + 2.0 * self.half_backlash
        d_t = Brow @ w_t - dg1 * om1 - dg2 * om2
        db_t = self.Bb @ w_t + dgb1 * om1 + dgb2 * om2
        cr = self.damping_ratio_coef
        ind = (d > 0.0) & (d + cr * d_t > 0.0)            # in contact and pressing (a slice never pulls)
        inb = (db < 0.0) & (db + cr * db_t < 0.0)
        kd = k * ind
        kb = k * inb
        Fd = kd * (d + cr * d_t)
        Fb = kb * (db + cr * db_t)
        return dict(k=k, dk=dk, d=d, db=db, d_t=d_t, db_t=db_t, ind=ind, inb=inb, kd=kd, kb=kb, Fd=Fd, Fb=Fb,
                    dg1=dg1, dg2=dg2, dgb1=dgb1, dgb2=dgb2, Brow=Brow, dsb=dsb, dBw=float(self._dB @ w),
                    dBwt=float(self._dB @ w_t))

    def _qw_fast(self, c, phi1):
        Qw = -(c["Fd"] @ c["Brow"] + c["Fb"] @ self.Bb)
        fr = None
        if self.mu:
            vals, slopes = self._fric_table(phi1)
            S = self.geometry.n_slices
            fr = (vals[:S], vals[S:2 * S], slopes[:S], slopes[S:2 * S], vals[2 * S:], slopes[2 * S:])
            Fd = c["Fd"]
            Qw += self.mu * ((Fd @ fr[0]) * self._bf + (Fd @ fr[1]) * self._bh + (Fd @ fr[4]) * self._bt)
        return Qw, fr

    def _kernel_gaps(self, phi1: float, phi2: float) -> tuple:
        """The six gap arrays (S,) of the compiled kernel at the actual spin angles [rad]."""
        S = self.geometry.n_slices
        if self.gap is None:
            z = self._zeros
            return z, z, z, z, z, z
        return tuple(np.ascontiguousarray(np.broadcast_to(np.asarray(x, float), (S,)))
                     for x in self._gaps(phi1, phi2))

    def _kernel_tables(self) -> tuple:
        st = self.stiffness
        ft = self._fric_table if self._fric_table is not None else st
        return (self.B, self.Bb, st.table, st.slope, st.cpr, self._fric_table is not None, ft.table, ft.slope,
                float(self.mu), self._bf, self._bh, self._bt, self._pos_table.table, self._pos_table.slope, self._dB,
                float(self.half_backlash), float(self.damping_ratio_coef))

    def _kernel(self, t, q, q_t, want_jac, f_q=1.0, f_qt=0.0):
        from gearbox_mbs.contact.mesh_kernel import mesh_eval

        pn1, pn2, on1, on2 = self.nominal(t)
        # the gap needs the actual spin angles (the kernel computes them again internally)
        gaps = self._kernel_gaps(*self._spin_angles(q, pn1, pn2)) if self.gap is not None else self._kernel_gaps(0, 0)
        return mesh_eval(np.asarray(q, float), np.asarray(q_t, float), pn1, pn2, on1, on2, self.L1, self.L2,
                         self.p_ref1, self.p_ref2, self._HX[0], self._HY[0], self._HX[1], self._HY[1],
                         *self._kernel_tables(), *gaps, want_jac, float(f_q), float(f_qt),
                         self.assume_mode)

    def _kernel_small(self, t, w, w_t, want_jac, f_q=1.0, f_qt=0.0):
        from gearbox_mbs.contact.mesh_kernel import mesh_eval_small

        pn1, pn2, on1, on2 = self.nominal(t)
        w = np.asarray(w, float)
        gaps = self._kernel_gaps(pn1 + w[5], pn2 + w[11])
        return mesh_eval_small(w, np.asarray(w_t, float), pn1, pn2, on1, on2, *self._kernel_tables(), *gaps,
                               want_jac, float(f_q), float(f_qt), self.assume_mode)

    def force(self, t, q, q_t) -> np.ndarray:
        """Generalised force (14,) on the node coordinates (Exudyn right-hand side) [N, N·m]."""
        if self.compiled:
            return self._kernel(t, q, q_t, False)[0]
        w, w_t, G, a, phi1, phi2, om1, om2 = self._state(t, q, q_t)
        c = self._contact(w, w_t, phi1, phi2, om1, om2)
        Qw, _ = self._qw_fast(c, phi1)
        Q = np.empty(14)
        Q[0:3] = Qw[0:3]
        Q[3:7] = Qw[3:6] @ G[0]
        Q[7:10] = Qw[6:9]
        Q[10:14] = Qw[9:12] @ G[1]
        return Q

    def _small_jacobians(self, c, fr) -> tuple[np.ndarray, np.ndarray]:
        """``∂Q_w/∂w`` and ``∂Q_w/∂w_t`` (12×12 each) of the contact state ``c`` (:meth:`_contact`) and the
        friction weights ``fr`` (:meth:`_qw_fast`)."""
        cr = self.damping_ratio_coef
        kd, kb = c["kd"], c["kb"]
        B, Bb = c["Brow"], self.Bb
        # dF/dw: effective rows (gap angle dependence in the spin columns), the stiffness variation and the
        # rows' dependence on the contact position s̄(φ1)
        dFd = kd[:, None] * B
        dFd[:, 5] -= kd * c["dg1"]
        dFd[:, 11] -= kd * c["dg2"]
        dFd[:, 5] += c["dk"] * c["ind"] * (c["d"] + cr * c["d_t"])
        dFd[:, 5] += kd * c["dsb"] * (c["dBw"] + cr * c["dBwt"])
        dFb = kb[:, None] * Bb
        dFb[:, 5] += kb * c["dgb1"]
        dFb[:, 11] += kb * c["dgb2"]
        dFb[:, 5] += c["dk"] * c["inb"] * (c["db"] + cr * c["db_t"])
        # dF/dw_t
        dFd_t = (cr * kd)[:, None] * B
        dFd_t[:, 5] -= cr * kd * c["dg1"]
        dFd_t[:, 11] -= cr * kd * c["dg2"]
        dFb_t = (cr * kb)[:, None] * Bb
        dFb_t[:, 5] += cr * kb * c["dgb1"]
        dFb_t[:, 11] += cr * kb * c["dgb2"]
        dQ_dw = -(B.T @ dFd + Bb.T @ dFb)
        dQ_dw[:, 5] -= (c["Fd"] @ c["dsb"]) * self._dB
        dQ_dwt = -(B.T @ dFd_t + Bb.T @ dFb_t)
        if fr is not None:
            f, h, df, dh, fz, dfz = fr
            f = f * c["ind"]
            h = h * c["ind"]
            fz = fz * c["ind"]
            rowF = f @ dFd
            rowH = h @ dFd
            rowT = fz @ dFd
            Fd = c["Fd"]
            rowF[5] += Fd @ (df * c["ind"])
            rowH[5] += Fd @ (dh * c["ind"])
            rowT[5] += Fd @ (dfz * c["ind"])
            dQ_dw += self.mu * (np.outer(self._bf, rowF) + np.outer(self._bh, rowH) + np.outer(self._bt, rowT))
            dQ_dwt += self.mu * (np.outer(self._bf, f @ dFd_t) + np.outer(self._bh, h @ dFd_t)
                                 + np.outer(self._bt, fz @ dFd_t))
        return dQ_dw, dQ_dwt

    # --- small-motion coordinates (the linear formulation: the coordinates *are* w) ---------------
    def _small_state(self, t, w, w_t):
        pn1, pn2, on1, on2 = self.nominal(t)
        w = np.asarray(w, float)
        w_t = np.asarray(w_t, float)
        return self._contact(w, w_t, pn1 + w[5], pn2 + w[11], on1 + w_t[5], on2 + w_t[11]), pn1 + w[5]

    def force_small(self, t, w, w_t) -> np.ndarray:
        """Generalised force Q_w (12,) [N, N·m] on small-motion coordinates ``w``, ``w_t`` (12,) of the two
        gear halves (``w = [u, θ_x, θ_y, ε]`` each, ε the spin deviation from the nominal angle)."""
        if self.compiled:
            return self._kernel_small(t, w, w_t, False)[0]
        c, phi1 = self._small_state(t, w, w_t)
        return self._qw_fast(c, phi1)[0]

    def jacobian_small(self, t, w, w_t, f_q: float = 1.0, f_qt: float = 0.0) -> np.ndarray:
        """``f_q ∂(−Q_w)/∂w + f_qt ∂(−Q_w)/∂w_t`` (12×12) on small-motion coordinates."""
        if self.compiled:
            return self._kernel_small(t, w, w_t, True, f_q, f_qt)[1]
        c, phi1 = self._small_state(t, w, w_t)
        _, fr = self._qw_fast(c, phi1)
        if self.jacobian_assumes_contact:
            c = self._assumed_contact(c)
        dQ_dw, dQ_dwt = self._small_jacobians(c, fr)
        return -(f_q * dQ_dw + f_qt * dQ_dwt)

    @property
    def assume_mode(self) -> int:
        """The kernel's ``assume_contact``: 0 off, 1 (no load yet: drive flanks), 2 (coast: back flanks)."""
        return (2 if self.coast else 1) if self.jacobian_assumes_contact else 0

    def _assumed_contact(self, c: dict) -> dict:
        """The contact state ``c`` with every slice in contact on the flank that carries the load (Newton matrix
        only): off its back flank in drive contact, or — when the back flanks carry more, or as much in coast —
        off its drive flank in back contact."""
        c = dict(c)
        cr = self.damping_ratio_coef
        back, drive = -np.sum(c["Fb"]), np.sum(c["Fd"])
        if back > drive or (self.coast and back >= drive):
            c["inb"] = ~c["ind"]
            c["kb"] = c["k"] * c["inb"]
            c["Fb"] = c["kb"] * (c["db"] + cr * c["db_t"])
        else:
            c["ind"] = ~c["inb"]
            c["kd"] = c["k"] * c["ind"]
            c["Fd"] = c["kd"] * (c["d"] + cr * c["d_t"])
        return c

    def jacobian(self, t, q, q_t, f_q: float = 1.0, f_qt: float = 0.0) -> np.ndarray:
        """``f_q ∂(−Q)/∂q + f_qt ∂(−Q)/∂q_t`` (14×14), Exudyn's ODE2 Jacobian convention."""
        if self.compiled:
            return self._kernel(t, q, q_t, True, f_q, f_qt)[1]
        w, w_t, G, a, phi1, phi2, om1, om2 = self._state(t, q, q_t)
        c = self._contact(w, w_t, phi1, phi2, om1, om2)
        Qw, fr = self._qw_fast(c, phi1)
        dQ_dw, dQ_dwt = self._small_jacobians(self._assumed_contact(c) if self.jacobian_assumes_contact else c, fr)
        # chain rule through A = ∂w/∂q = blockdiag(I, G1, I, G2)
        A = np.zeros((12, 14))
        A[0, 0] = A[1, 1] = A[2, 2] = A[6, 7] = A[7, 8] = A[8, 9] = 1.0
        A[3:6, 3:7] = G[0]
        A[9:12, 10:14] = G[1]
        # ∂w_t/∂q (through the Hessians of the rotation rows)
        W = np.zeros((12, 14))
        Jq = A.T @ dQ_dw @ A
        for i, L in enumerate((self.L1, self.L2)):
            o = 7 * i + 3
            r = 6 * i + 3
            Hs = L.T @ _spin_hessian(a[i]) @ L
            Jq[o:o + 4, o:o + 4] += Qw[r] * self._HX[i] + Qw[r + 1] * self._HY[i] + Qw[r + 2] * Hs
            qt4 = q_t[o:o + 4]
            W[r, o:o + 4] = self._HX[i] @ qt4
            W[r + 1, o:o + 4] = self._HY[i] @ qt4
            W[r + 2, o:o + 4] = Hs @ qt4
        AtD = A.T @ dQ_dwt
        Jq += AtD @ W
        return -(f_q * Jq + f_qt * (AtD @ A))

    # --- post-processing (vectorised over time) ----------------------------------------------------
    def channels(self, t, Q, Q_t) -> dict[str, np.ndarray]:
        """Per-time mesh quantities from node coordinates over time.

        Parameters
        ----------
        t : (N,) time [s]; Q, Q_t : (N, 14) node coordinates [m, -] and velocities [m/s, 1/s]

        Returns
        -------
        dict with ``force`` (N,) total normal force Σ F_j (drive positive, back negative) [N],
        ``force_vec`` (N, 3) normal force of gear 1 on gear 2 [N], ``dte`` (N,) mean normal approach of the
        slices from the displacements (gaps excluded) divided by cos β_b, i.e. along the transverse line
        of action [m], ``contact_fraction`` (N,) share of slices in drive contact (and pressing) [-],
        ``slice_force`` (N, S) normal slice forces [N], ``friction`` (N,) friction force of gear 1 on gear 2
        along ``w_s = e_z × t`` Σ μ F_j f_j [N] (signed: f_j the tooth-averaged sliding sign), ``slice_friction``
        (N, S) [N], ``contact_force`` (N,) magnitude of the total (normal + friction) contact force [N].
        """
        states = []
        for m in range(len(t)):
            w, w_t, _, phis, omega, _ = self.small_motion(Q[m], Q_t[m], t[m])
            states.append((w, w_t, phis, omega))
        return self._channels(states)

    def channels_small(self, t, W, W_t) -> dict[str, np.ndarray]:
        """:meth:`channels` from small-motion coordinates ``W``, ``W_t`` (N, 12) [m, rad; m/s, rad/s]."""
        if self.compiled:
            return self._channels_compiled(t, W, W_t)
        states = []
        for m in range(len(t)):
            pn1, pn2, on1, on2 = self.nominal(t[m])
            w, w_t = W[m], W_t[m]
            states.append((w, w_t, np.array([pn1 + w[5], pn2 + w[11]]), np.array([on1 + w_t[5], on2 + w_t[11]])))
        return self._channels(states)

    def _channels_compiled(self, t, W, W_t) -> dict[str, np.ndarray]:
        """:meth:`channels_small` with the slice forces of every step from one numba call (same arithmetic)."""
        from gearbox_mbs.contact.mesh_kernel import slice_history

        W = np.ascontiguousarray(W, float)
        W_t = np.ascontiguousarray(W_t, float)
        nom = np.array([self.nominal(tt) for tt in t]).reshape(len(t), 4)
        pn, on = np.ascontiguousarray(nom[:, :2]), np.ascontiguousarray(nom[:, 2:])
        if self.gap is None:
            gaps = np.zeros((1, 6, self.geometry.n_slices))
        elif hasattr(self.gap, "many"):
            gv = _both_flanks(self.gap.many(pn[:, 0] + W[:, 5], pn[:, 1] + W[:, 11]))
            shape = (len(t), self.geometry.n_slices)
            gaps = np.ascontiguousarray(np.stack([np.broadcast_to(np.asarray(g, float), shape) for g in gv], axis=1))
        else:
            gaps = np.array([self._kernel_gaps(pn[m, 0] + W[m, 5], pn[m, 1] + W[m, 11]) for m in range(len(t))])
        st = self.stiffness
        F, drive, back = slice_history(W, W_t, pn, on, self.B, self.Bb, st.table, st.slope, st.cpr,
                                       float(self.half_backlash), float(self.damping_ratio_coef), gaps,
                                       self._pos_table.table, self._pos_table.slope, self._dB)
        n, nb = self.geometry.normal, self.geometry.normal_back
        cosb = np.hypot(n[0], n[1])
        fvec = (F * drive).sum(1)[:, None] * n[None, :] + (F * back).sum(1)[:, None] * nb[None, :]
        S = self.geometry.n_slices
        if self._fric_table is not None:
            fw = np.array([self._fric_table(pn[m, 0] + W[m, 5])[0][:S] for m in range(len(t))]).reshape(len(t), S)
            sfr = self.mu * F * drive * fw
        else:
            sfr = np.zeros_like(F)
        return self._with_friction(dict(force=F.sum(1), force_vec=fvec, dte=(W @ self.B.T).mean(1) / cosb,
                                        contact_fraction=drive.mean(1), slice_force=F), sfr)

    def _with_friction(self, out: dict, slice_friction) -> dict:
        """``out`` with ``friction``, ``slice_friction`` and ``contact_force`` from the slice friction forces
        (N, S) [N] along ``w_s``."""
        fr = slice_friction.sum(1)
        total = out["force_vec"] + fr[:, None] * self.geometry.friction_dir[None, :]
        out.update(friction=fr, slice_friction=slice_friction, contact_force=np.linalg.norm(total, axis=1))
        return out

    def _channels(self, states) -> dict[str, np.ndarray]:
        N = len(states)
        S = self.geometry.n_slices
        force = np.empty(N)
        fvec = np.empty((N, 3))
        dte = np.empty(N)
        frac = np.empty(N)
        sf = np.empty((N, S))
        sfr = np.zeros((N, S))
        n, nb = self.geometry.normal, self.geometry.normal_back
        cosb = np.hypot(n[0], n[1])
        for m, (w, w_t, phis, omega) in enumerate(states):
            st = self.slices(w, w_t, phis, omega)
            F = st["F"]
            force[m] = F.sum()
            fvec[m] = np.where(st["drive"], F, 0.0).sum() * n + np.where(st["back"], F, 0.0).sum() * nb
            dte[m] = (self.B @ w).mean() / cosb
            frac[m] = st["drive"].mean()
            sf[m] = F
            if self.mu:
                sfr[m] = self.mu * np.where(st["drive"], F, 0.0) * self._friction(phis[0], st["drive"])[0]
        return self._with_friction(dict(force=force, force_vec=fvec, dte=dte, contact_fraction=frac, slice_force=sf),
                                   sfr)


class TabulatedStiffness:
    """Periodic slice stiffness tabulated over one mesh cycle, linearly interpolated (fast evaluation).

    Parameters
    ----------
    table : (N, S) slice stiffnesses [N/m] at mesh phases ``i / N`` [cycles], i = 0 … N−1
    cycles_per_rad : mesh cycles per radian of the pinion, z1 / (2π) [1/rad]

    ``__call__(phi1)`` returns ``(k (S,), dk/dphi1 (S,))``; the derivative is that of the interpolant,
    i.e. exact for the force law actually evaluated.
    """

    def __init__(self, table, cycles_per_rad: float):
        t = np.asarray(table, float)
        self.N = t.shape[0]
        self.table = np.vstack([t, t[:1]])
        self.slope = np.diff(self.table, axis=0) * self.N
        self.cpr = float(cycles_per_rad)

    @classmethod
    def from_function(cls, k_of_phase, n_slices: int, cycles_per_rad: float, n_table: int = 1024):
        """Tabulate ``k_of_phase(phases (N,)) -> (N, S)`` [N/m] on ``n_table`` points per cycle."""
        ph = np.arange(n_table) / n_table
        tab = np.asarray(k_of_phase(ph), float).reshape(n_table, n_slices)
        return cls(tab, cycles_per_rad)

    def __call__(self, phi1: float):
        x = (phi1 * self.cpr) % 1.0 * self.N
        i = int(x)
        if i >= self.N:
            i = self.N - 1
        f = x - i
        s = self.slope[i]
        return self.table[i] + f * (s / self.N), s * self.cpr


@dataclass
class LinearSpurMesh:
    """Bilateral linear spur mesh spring along one transverse line of action (small-motion coordinates).

    δ = b · w on ``w = [w_1 | w_2]`` (12,), ``b = [n, r1 × n | −n, −r2 × n]`` the row of one contact point
    at the pitch point (:meth:`HalfMeshGeometry.rows`, one slice at the face centre: spin entries r_b1, r_b2),
    F = k(t) δ + c(t) δ̇ for either sign of δ (no backlash, no contact loss), k(t) = k(φ_nom,1(t)) at the
    *nominal* pinion angle (a linear time-periodic system, as linear rotordynamics codes such as ROSS's
    ``MultiRotor`` define it), damping c = 2 ζ √(k m_eq) following the stiffness.

    The linear formulation holds the constant part k̄ b bᵀ, c̄ b bᵀ (:meth:`matrix_part`: k̄ the mean of the
    table, c̄ = 2 ζ √(k̄ m_eq)) in its constant matrices; ``force_small`` / ``jacobian_small`` (the interface of
    :class:`SlicedHalfMesh`'s small-motion path) give the rest, Q_w = −((k − k̄) δ + (c − c̄) δ̇) b — zero for a
    constant stiffness (``constant``), which the formulation then leaves out of its force function.

    Parameters
    ----------
    geometry : :class:`HalfMeshGeometry` with one slice
    stiffness : :class:`TabulatedStiffness` with one column [N/m] over the mesh cycle
    nominal : callable ``t [s] -> (phi_nom1, phi_nom2, omega_nom1, omega_nom2)`` [rad, rad/s]
    damping_ratio : ζ [-]
    equivalent_mass : m_eq of the two gears on the line of action [kg]
    """

    geometry: HalfMeshGeometry
    stiffness: "TabulatedStiffness"
    nominal: Callable[[float], tuple[float, float, float, float]]
    damping_ratio: float = 0.0
    equivalent_mass: float = 0.0
    compiled: bool = False          # the per-law (numpy) path of the linear formulation

    def __post_init__(self):
        if self.geometry.n_slices != 1:
            raise ValueError(f"LinearSpurMesh needs a geometry of one slice, got {self.geometry.n_slices}")
        st = self.stiffness
        if not isinstance(st, TabulatedStiffness) or st.table.shape[1] != 1:
            raise ValueError("LinearSpurMesh needs a one-column TabulatedStiffness")
        self.b = np.hstack(self.geometry.rows(False))[0].copy()        # (12,)
        self._bb = np.outer(self.b, self.b)
        self._zeta_m = 2.0 * self.damping_ratio * math.sqrt(self.equivalent_mass)
        col = st.table[:-1, 0]
        self.constant = bool(np.ptp(col) == 0.0)
        self._mean = self._with_damping(float(np.mean(col)))
        self._table = (st.table[:, 0].tolist(), st.N, st.cpr)        # scalar interpolation (one call per iteration)

    def _with_damping(self, k: float) -> tuple[float, float]:
        return k, (self._zeta_m * math.sqrt(k) if k > 0.0 else 0.0)

    def matrix_part(self) -> tuple[float, float]:
        """(k̄ [N/m], c̄ [N·s/m]) of the constant spring-damper k̄ b bᵀ, c̄ b bᵀ held in the model's matrices."""
        return self._mean

    def stiffness_damping(self, t: float) -> tuple[float, float]:
        """k [N/m] and c [N·s/m] at time ``t`` [s]."""
        if self.constant:
            return self._mean
        tab, N, cpr = self._table
        x = (self.nominal(t)[0] * cpr) % 1.0 * N
        i = min(int(x), N - 1)
        return self._with_damping(tab[i] + (x - i) * (tab[i + 1] - tab[i]))

    def force_small(self, t, w, w_t) -> np.ndarray:
        """Generalised force (12,) [N, N·m] beyond :meth:`matrix_part` on the two gears' small-motion coordinates."""
        k, c = self.stiffness_damping(t)
        b = self.b
        return (-((k - self._mean[0]) * float(np.dot(b, w)) + (c - self._mean[1]) * float(np.dot(b, w_t)))) * b

    def jacobian_small(self, t, w, w_t, f_q: float = 1.0, f_qt: float = 0.0) -> np.ndarray:
        """``f_q ∂(−Q_w)/∂w + f_qt ∂(−Q_w)/∂w_t`` (12×12) of :meth:`force_small`."""
        k, c = self.stiffness_damping(t)
        return (f_q * (k - self._mean[0]) + f_qt * (c - self._mean[1])) * self._bb

    def channels_small(self, t, W, W_t) -> dict[str, np.ndarray]:
        """Mesh channels over time from ``W``, ``W_t`` (N, 12): ``force`` (N,) = k δ + c δ̇ [N] along ``normal``
        (the whole spring), ``force_vec`` (N, 3) of gear 1 on gear 2 [N], ``dte`` (N,) = δ [m] (a spur mesh: the
        transverse line of action), ``contact_fraction`` (N,) = 1 (bilateral), ``slice_force`` (N, 1) [N],
        ``friction`` (N,) = 0 (no friction model), ``contact_force`` (N,) = |force| [N]."""
        d, d_t = np.asarray(W, float) @ self.b, np.asarray(W_t, float) @ self.b
        kc = np.array([self.stiffness_damping(tt) for tt in t]).reshape(len(t), 2)
        F = kc[:, 0] * d + kc[:, 1] * d_t
        return dict(force=F, force_vec=F[:, None] * self.geometry.normal[None, :], dte=d,
                    contact_fraction=np.ones(len(t)), slice_force=F[:, None], friction=np.zeros(len(t)),
                    slice_friction=np.zeros((len(t), 1)), contact_force=np.abs(F))
