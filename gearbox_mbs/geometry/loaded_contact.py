"""Loaded tooth contact and static transmission error of a helical or herringbone pair (pure numpy).

Quasi-static: rigid gear bodies, elastic teeth; the pinion is turned against the held gear through one or
more mesh cycles and at every mesh phase φ the contact is solved for the torque.

Contact points. Each helix half is cut into the slices of :class:`~gearbox_mbs.geometry.slices.HelixSlices`.
Tooth pair n lies in slice j at roll position u = φ_j − n [base pitches from the start of contact A]. A
(pair, slice) is a contact point when its strip [u − Δ/2, u + Δ/2] overlaps the contact window
[−e, ε_α + e] (e = ``extension`` when ``extended_contact``, else 0). Its stiffness is the slices' exact strip
integral of the single-pair shape f (ISO c′-based, see slices.py), with f held at its end values beyond
[0, ε_α] (the tip corner carries the stiffness of the end of the path: 1 for the 'constant' shape, 0 for
'smooth', whose ramps already stand for a softened entry and exit). Along the transverse line of action
the point has the stiffness k = k_normal cos²β_b and the gap

    g = micro-geometry of pinion + gear (:mod:`~gearbox_mbs.geometry.tooth_modifications`) at the
        touching point + rigid corner gap beyond A or E (:mod:`~gearbox_mbs.geometry.corner_contact`)
        + mounting deviations (:class:`~gearbox_mbs.geometry.deviations.HalfDeviation`, along the normal,
        ÷ cos β_b),

so the window of each pair follows from the loaded geometry: premature contact before A and extended
contact after E happen where the approach exceeds the corner gap.

Equilibrium. With x the rigid approach of the pinion along the transverse line of action (the static
transmission error, r_b1 θ1 against the held gear) [m] and, for a floating herringbone pinion, w its axial
shift [m], the rigid approach of a point is d = a x + s tan β_b w − g (a = lever of the corner normal,
1 on the path; s = ``HelixSlices.hand``). Unilateral contact and the torque balance follow from the convex
energy Π(x, w) = Σ_pairs E_pair(d) − (T1/r_b1) x, with

    uncoupled slices:  E = ½ Σ k max(d, 0)²  (force p = k max(d, 0)),
    coupled slices:    E = min_v [½ vᵀ K_b v + ½ Σ k_l max(d − v, 0)²],  p = k_l max(d − v, 0),

i.e. with coupling each point is a local contact spring k_l = k/(1 − φ_b) in series with a bending layer
k_b = k/φ_b (φ_b = ``bending_share``, the part of the pair compliance in tooth bending and gear body;
series stiffness k as before), and the bending layers of the points of one tooth pair are joined by a
shear layer along the face (a Pasternak bed of springs): K_b = diag(k_b) + k_c L (L: Laplacian of the
chain of neighbouring slices of that pair, free ends; k_c = (λ/Δζ)² k_b,plateau, i.e. shear stiffness G = λ² c_b
per spring-bed stiffness c_b per unit face width). Its point-load response decays like e^(−|ζ|/λ), as the
deflection of a 3-D FE tooth along its face does; that FE (a rack tooth on its rim,
``validation/ste_tooth_fe.py``) is matched by λ = 1.87 m_n, φ_b = 0.49 under a linear line load (0.4 % rms,
including the stiffer heavily loaded end; its point-load spread gives λ = 1.91 m_n). A uniform
deflection is not coupled (the mesh stiffness of the perfect pair is unchanged); a slope or a curvature
along a contact line is (the free ends of a chain take more load when its deflection has a slope there,
as at the heavily loaded end of a misaligned face). λ = 0 (``coupling_length``) is the uncoupled limit.
The local layer keeps the forces per unit face width bounded as the slices get thinner (a pure shear
layer would put point forces at the chain ends). The ends of a chain are where the contact line leaves
the active flank (tip, root, face ends); the tooth beyond them is not part of the layer.

∇Π = 0 gives Σ a p = T1/r_b1 (torque) and Σ s p = 0 (axial float); it is found by a damped Newton method
on Π (exact once the contact set settles). The unloaded transmission error is the rigid first contact
(the limit T1 → 0): min g per half.
"""

from __future__ import annotations


import math
from dataclasses import dataclass, field, replace

import numpy as np

from gearbox_mbs.errors import ParameterError, check_bool, check_int, check_real
from gearbox_mbs.geometry.corner_contact import corner_contact
from gearbox_mbs.geometry.deviations import HalfDeviation, slice_gap
from gearbox_mbs.geometry.slices import HelixSlices
from gearbox_mbs.geometry.tooth_modifications import flank_gap, resolve_modifications, roll_lengths

#: default reach of the contact window beyond A and E [base pitches] (the corner gap there is mm-sized)
EXTENSION = 0.3

#: default share of a slice's compliance in the coupled layer [-]: the fit of a 3-D FE rack tooth on its rim
#: under a linear line load (``validation/ste_tooth_fe.py``: 0.49 with λ = 1.87 m_n, 0.4 % rms)
BENDING_SHARE = 0.5

#: coupling length of that FE tooth per normal module [-] (``coupling_length`` is 0 unless given)
COUPLING_LENGTH_PER_MODULE = 1.9


def _halves(slices):
    """(('L', HelixSlices), …) from one HelixSlices or a (left, right) pair, checked."""
    if isinstance(slices, HelixSlices):
        return (("L", slices),)
    try:
        left, right = slices
    except (TypeError, ValueError):
        raise ParameterError("slices", slices, "must be a HelixSlices or a (left, right) pair of them") from None
    for name, sl in (("L", left), ("R", right)):
        if not isinstance(sl, HelixSlices):
            raise ParameterError(f"slices[{name}]", type(sl).__name__, "must be a HelixSlices")
    if left.geometry != right.geometry or left.n_slices != right.n_slices or left.shape != right.shape:
        raise ParameterError("slices", "(left, right)", "the two halves must share geometry, slice count and shape")
    if left.hand == right.hand:
        raise ParameterError("slices", (left.hand, right.hand), "the halves of a herringbone pair need opposite hands")
    return (("L", left), ("R", right))


@dataclass
class _Points:
    """Contact points at one mesh phase (arrays (N,)) and the chains of one tooth pair each."""

    half: np.ndarray
    slice: np.ndarray
    pair: np.ndarray
    u: np.ndarray
    k: np.ndarray
    gap: np.ndarray
    lever: np.ndarray
    axial: np.ndarray
    chains: list


class _Mesh:
    """The halves, their resolved micro-geometry and the contact settings of one problem."""

    def __init__(self, slices, mods, devs, extended_contact, extension):
        self.halves = _halves(slices)
        sl0 = self.halves[0][1]
        self.geometry = g = sl0.geometry
        self.cb, self.tb = math.cos(g.beta_b), math.tan(g.beta_b)
        mods, self.devs = list(mods), list(devs)
        for d in self.devs:
            if not isinstance(d, HalfDeviation):
                raise ParameterError("deviations", type(d).__name__, "must hold HalfDeviation items")
        # a modification given as a deviation is solved per tooth pair like the others, not slice-averaged
        mods += [d.flank_modification for d in self.devs if d.modification]
        self.devs = [replace(d, modification=()) if d.modification else d for d in self.devs]
        self.flanks = {name: resolve_modifications(mods, g, name) for name, _ in self.halves}
        if extended_contact is None:
            extended_contact = not g.internal
        check_bool("extended_contact", extended_contact)
        if extended_contact and g.internal:
            raise ParameterError("extended_contact", True, "corner contact is implemented for external meshes only")
        self.extended = extended_contact
        self.ext = (check_real("extension", extension, 0.0, 1.0, lo_open=True, unit="base pitches")
                    if extended_contact else 0.0)
        sh = sl0._shape
        self.shape = sh
        self.f0, self.f1 = float(sh.f(0.0)), float(sh.f(sh.ea))
        self.u_lo, self.u_hi = -self.ext, sh.ea + self.ext

    def _cum(self, u):
        """∫_{u_lo}^{u} f_ext (the shape held at its end values outside [0, ε_α]) [base pitches]."""
        sh, lo, hi = self.shape, self.u_lo, self.u_hi
        u = np.clip(u, lo, hi)
        return (self.f0 * (np.minimum(u, 0.0) - lo) + sh.cum(u) + self.f1 * np.maximum(u - sh.ea, 0.0))

    def _f(self, u):
        inside = (u >= self.u_lo) & (u <= self.u_hi)
        return np.where(inside, np.where(u < 0, self.f0, np.where(u > self.shape.ea, self.f1, self.shape.f(u))), 0.0)

    def points(self, phase: float) -> _Points:
        g = self.geometry
        cols = {k: [] for k in ("half", "slice", "pair", "u", "k", "gap", "lever", "axial")}
        chains, n0 = [], 0
        for ih, (name, sl) in enumerate(self.halves):
            pj = sl.slice_phase(phase)
            dl = sl.slice_span
            h = 0.5 * dl if sl.average else 0.0
            ks = sl.k_single * self.cb ** 2           # plateau stiffness of one slice, transverse
            pins, gears = self.flanks[name]
            dev_g = 0.0
            if self.devs:
                th1 = 2.0 * math.pi * phase / g.z1
                th2 = (1.0 if g.internal else -1.0) * th1 * g.z1 / g.z2
                dev_g = slice_gap(self.devs, name, sl, phase, th1, th2)[0] / self.cb
            n_lo = math.ceil(pj.min() - self.u_hi - h - 1e-12)
            n_hi = math.floor(pj.max() - self.u_lo + h + 1e-12)
            for n in range(n_lo, n_hi + 1):
                u = pj - n
                if h > 1e-12:
                    k = ks / dl * (self._cum(u + h) - self._cum(u - h))
                else:
                    k = ks * self._f(u)
                j = np.nonzero(k > 1e-12 * ks)[0]
                if not j.size:
                    continue
                uj = u[j]
                if self.extended:
                    cc = corner_contact(g, uj)
                    cgap, lev, r1, r2 = cc["gap"], cc["lever"], cc["rho1"], cc["rho2"]
                else:
                    r1, r2 = roll_lengths(g, uj)
                    cgap, lev = np.zeros_like(uj), np.ones_like(uj)
                zj = sl.zeta[j]
                gap = cgap + flank_gap(pins, r1, zj, n) + flank_gap(gears, r2, zj, n)
                if self.devs:
                    gap = gap + dev_g[j]
                ok = np.isfinite(gap)
                j, uj, gap, lev, kj = j[ok], uj[ok], gap[ok], lev[ok], k[j][ok]
                if not j.size:
                    continue
                m = len(j)
                for key, val in (("half", np.full(m, ih)), ("slice", j), ("pair", np.full(m, n)), ("u", uj),
                                 ("k", kj), ("gap", gap), ("lever", lev),
                                 ("axial", np.full(m, sl.hand * self.tb))):
                    cols[key].append(val)
                # consecutive slices of one pair share its tooth (a gap in j, after dropping unreachable
                # points, splits the chain)
                for part in np.split(np.arange(n0, n0 + m), np.nonzero(np.diff(j) > 1)[0] + 1):
                    chains.append(part)
                n0 += m
        arr = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in cols.items()}
        for k in ("half", "slice", "pair"):
            arr[k] = arr[k].astype(np.int64)
        return _Points(chains=chains, **arr)


def _bending_matrix(k_b, chains, kc):
    """Stiffness of the bending layer, sparse (N, N) [N/m]: diag(k_b) + k_c L, L the Laplacian of the chain of
    neighbouring slices of each tooth pair (free ends): a shear layer joining the bending springs."""
    import scipy.sparse as sp

    n = len(k_b)
    rows, cols = [np.arange(n)], [np.arange(n)]
    vals = [np.asarray(k_b, float)]
    for ch in chains:
        if len(ch) < 2:
            continue
        i, j = ch[:-1], ch[1:]
        one = np.full(len(i), kc)
        rows += [i, j, i, j]
        cols += [i, j, j, i]
        vals += [one, one, -one, -one]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def _newton(energy, z0, max_iter: int, what: str):
    """Damped Newton on a convex C¹ piecewise-quadratic energy. ``energy(z, need)`` returns (Π, ∇Π, H, scale)
    (H, dense or sparse, only if ``need``); stops when |∇Π| ≤ 1e-11 scale."""
    import warnings

    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    z = np.array(z0, float)
    for it in range(1, max_iter + 1):
        pi0, grad, h, scale = energy(z, True)
        if np.abs(grad).max() <= 1e-11 * scale:
            return z, it
        try:
            with warnings.catch_warnings():   # a singular H (too little contact) is handled below
                warnings.simplefilter("ignore")
                step = spla.spsolve(sp.csc_matrix(h), -grad) if sp.issparse(h) else np.linalg.solve(h, -grad)
            ok = np.all(np.isfinite(step))
        except (np.linalg.LinAlgError, RuntimeError):
            ok = False
        if not ok or grad @ step >= 0:  # too little contact for a unique step: regularised Newton step
            hd = np.asarray(h.todense()) if sp.issparse(h) else np.asarray(h)
            mu = 1e-9 * max(np.abs(np.diag(hd)).max() if hd.size else 1.0, 1.0)
            step = np.linalg.solve(hd + mu * np.eye(len(z)), -grad)
        slope, t = float(grad @ step), 1.0
        while t > 1e-14:
            trial = z + t * step
            if energy(trial, False)[0] <= pi0 + 1e-4 * t * slope + 1e-13 * abs(pi0):
                break
            t *= 0.5
        z = trial
    raise ParameterError(what, "no convergence", f"the contact did not settle within {max_iter} iterations")


def _solve_phase(pts: _Points, force: float, floating: bool, coupling=None, max_iter: int = 100):
    """Minimise Π at one phase; returns (x, w, forces (N,), iterations).

    ``coupling`` = None (uncoupled slices, unknowns x and w) or (k_c [N/m], bending share φ_b [-]): each
    point is a local spring k/(1 − φ_b) in series with a bending layer k/φ_b coupled along its tooth pair
    by k_c; the bending deflections v of all points are unknowns beside x and w.
    """
    A = np.column_stack([pts.lever, pts.axial])
    free = np.array([True, floating])
    A = A[:, free]
    nf = A.shape[1]
    k, g = pts.k, pts.gap
    rhs = np.zeros(nf)
    rhs[0] = force
    # start at the rigid first contact (both halves touching when floating) plus the load over the stiffness
    x0 = np.zeros(nf)
    m = [(g[pts.half == h] / pts.lever[pts.half == h]).min() for h in np.unique(pts.half)]
    if floating and len(m) == 2:
        x0[1] = (m[0] - m[1]) / (A[pts.half == 0][0, 1] - A[pts.half == 1][0, 1])
        x0[0] = m[0] - A[pts.half == 0][0, 1] * x0[1]
    else:
        x0[0] = min(m)
    x0[0] += force / max(k.sum(), 1e-300)
    floor = 1e-3 * float(k.sum())   # round-off of Σ k d: the gradient cannot get below ~1e-16 Σk |x|

    if coupling is None:
        def energy(z, need):
            d = A @ z - g
            dp = np.maximum(d, 0.0)
            p = k * dp
            act = dp > 0
            h = (A[act].T * k[act]) @ A[act] if need else None
            return 0.5 * float(p @ dp) - rhs @ z, A.T @ p - rhs, h, max(force, floor * abs(z[0]))

        z, it = _newton(energy, x0, max_iter, "loaded_contact")
        p = k * np.maximum(A @ z - g, 0.0)
    else:
        import scipy.sparse as sp

        kc, share = coupling
        n = len(k)
        kb = _bending_matrix(k / share, pts.chains, kc)
        kl = k / (1.0 - share)
        B = sp.hstack([sp.csr_matrix(A), -sp.identity(n, format="csr")]).tocsr()   # local compression e = B z − g
        top = np.zeros(nf + n)
        top[0] = force

        def energy(z, need):
            v = z[nf:]
            e = B @ z - g
            ep = np.maximum(e, 0.0)
            p = kl * ep
            kv = kb @ v
            grad = B.T @ p - top
            grad[nf:] += kv
            h = None
            if need:
                h = B.T @ sp.diags(np.where(ep > 0, kl, 0.0)) @ B
                h = h + sp.block_diag([sp.csr_matrix((nf, nf)), kb])
            return 0.5 * float(p @ ep + v @ kv) - force * z[0], grad, h, max(force, floor * abs(z[0]))

        z0 = np.concatenate([x0, np.zeros(n)])
        z, it = _newton(energy, z0, max_iter, "loaded_contact")
        p = kl * np.maximum(B @ z - g, 0.0)
    w = float(z[1]) if floating else 0.0
    return float(z[0]), w, p, it


@dataclass(frozen=True)
class LoadedContact:
    """Quasi-static loaded tooth contact over mesh phases.

    Attributes
    ----------
    halves : half names ('L', 'R') or ('L',)
    mesh_phase : (P,) mesh phases φ [cycles] (pinion angle θ1 = 2π φ / z1)
    approach : (P,) loaded static transmission error x of the pair along the transverse line of action [m]
    axial_shift : (P,) axial shift w of a floating pinion [m] (0 when held)
    half_approach : half → (P,) approach of that half x + s tan β_b w [m]
    unloaded : (P,) unloaded (rigid first-contact) transmission error of the pair [m]
    unloaded_half : half → (P,) the same per half [m]
    slice_force : half → (P, S) transverse force of each slice, summed over its tooth pairs [N]
    zeta : (S,) slice centres [m]
    points : per-phase contact points with their forces: dict of (Q,) arrays ``phase`` (index into
        mesh_phase), ``half`` (index into halves), ``slice``, ``pair``, ``u`` [base pitches], ``force`` [N]
        (along the point's normal, transverse), ``gap`` [m], ``lever`` [-] (its torque is r_b1 · lever · force)
    torque : pinion torque T1 [N·m]
    slice_width : Δζ [m]
    eps_alpha : ε_α [-];  p_bt : transverse base pitch [m];  rb1 : pinion base radius [m]
    coupling_length : λ [m] (0 = uncoupled slices)
    extended_contact : whether contact beyond A and E was allowed
    n_cycles : number of mesh cycles covered [-]
    iterations : (P,) Newton iterations per phase
    """

    halves: tuple
    mesh_phase: np.ndarray
    approach: np.ndarray
    axial_shift: np.ndarray
    half_approach: dict
    unloaded: np.ndarray
    unloaded_half: dict
    slice_force: dict
    zeta: np.ndarray
    points: dict
    torque: float
    slice_width: float
    eps_alpha: float
    p_bt: float
    rb1: float
    coupling_length: float
    extended_contact: bool
    n_cycles: int
    iterations: np.ndarray = field(repr=False)

    # ---------------------------------------------------------------- transmission error
    @property
    def ste_mean(self) -> float:
        """Mean loaded STE of the pair [m]."""
        return float(self.approach.mean())

    @property
    def ste_peak_to_peak(self) -> float:
        """Peak-to-peak loaded STE of the pair [m]."""
        return float(np.ptp(self.approach))

    def harmonics(self, signal=None, n: int = 6) -> np.ndarray:
        """Amplitudes [m] of mesh orders 1…n of ``signal`` (P,) [m] (default: the loaded STE of the pair),
        from its DFT over the whole window (mesh order h = bin h · n_cycles)."""
        x = self.approach if signal is None else np.asarray(signal, float)
        n = check_int("n", n, 1, 1000)
        c = np.fft.rfft(x) / len(x)
        idx = np.arange(1, n + 1) * self.n_cycles
        amp = np.zeros(n)
        ok = idx < len(c)
        amp[ok] = 2.0 * np.abs(c[idx[ok]])
        amp[ok & (2 * idx == len(x))] *= 0.5  # the Nyquist bin is real and not doubled
        return amp

    # ---------------------------------------------------------------- load distribution
    def mean_face_load(self, half: str) -> np.ndarray:
        """Cycle-mean load per unit face width of a half, (S,) [N/m] (transverse force)."""
        return self.slice_force[half].mean(axis=0) / self.slice_width

    def k_h_beta(self, half: str | None = None) -> float:
        """Face load factor K_Hβ = max / mean of the cycle-mean load per unit face width [-] of ``half``
        (``None``: the larger of the halves)."""
        if half is None:
            return max(self.k_h_beta(h) for h in self.halves)
        w = self.mean_face_load(half)
        return float(w.max() / w.mean()) if w.mean() > 0 else float("nan")

    @property
    def peak_line_load(self) -> float:
        """Largest load of one tooth pair per unit face width over all phases and slices [N/m] (transverse;
        the same number is the normal load per unit length of contact line)."""
        f = self.points["force"]
        return float(f.max() / self.slice_width) if f.size else 0.0

    @property
    def contact_window(self) -> tuple[float, float]:
        """Smallest and largest roll position u of a loaded point over all phases [base pitches]
        (the nominal path is [0, ε_α])."""
        u = self.points["u"][self.points["force"] > 0]
        return (float(u.min()), float(u.max())) if u.size else (float("nan"), float("nan"))

    def share(self, half: str) -> np.ndarray:
        """(P,) fraction of the transverse force carried by ``half`` [-]."""
        tot = sum(f.sum(axis=1) for f in self.slice_force.values())
        return self.slice_force[half].sum(axis=1) / tot


def loaded_contact(slices, torque: float, modifications=(), deviations=(), n_positions: int = 64,
                   n_cycles: int = 1, start_phase: float = 0.0, coupling_length: float = 0.0,
                   bending_share: float = BENDING_SHARE, extended_contact: bool | None = None,
                   extension: float = EXTENSION, floating: bool | None = None) -> LoadedContact:
    """Loaded tooth contact and static transmission error over ``n_cycles`` mesh cycles.

    Parameters
    ----------
    slices : one :class:`HelixSlices` (helical or spur pair, half 'L') or the (left, right) halves of a
        herringbone pair from :func:`~gearbox_mbs.geometry.slices.herringbone_slices`
    torque : pinion torque T1 [N·m], > 0 (drive flanks; the pinion drives counter-clockwise)
    modifications : :class:`~gearbox_mbs.geometry.tooth_modifications.FlankModification` items
    deviations : :class:`~gearbox_mbs.geometry.deviations.HalfDeviation` items (mounting: tilt,
        eccentricity, …; their gaps are uniform over the pairs of a slice)
    n_positions : mesh phases per cycle [-]
    n_cycles : mesh cycles [-] (pitch deviations repeat after z1, z2 or lcm(z1, z2) cycles)
    start_phase : first mesh phase [cycles]
    coupling_length : λ of the slice coupling [m], ≥ 0 (0 = uncoupled slices)
    bending_share : φ_b, part of a slice's compliance in the coupled bending layer [-], 0 < φ_b < 1
    extended_contact : allow premature/extended (corner) contact beyond A and E (default: on for
        external meshes)
    extension : how far beyond A and E corner contact is sought [base pitches]
    floating : axially free pinion (default True for a herringbone pair; False for one helix)
    """
    mesh = _Mesh(slices, modifications, deviations, extended_contact, extension)
    halves = mesh.halves
    check_real("torque", torque, 0.0, 1e9, lo_open=True, unit="N·m")
    npos = check_int("n_positions", n_positions, 1, 100000)
    ncyc = check_int("n_cycles", n_cycles, 1, 100000)
    if npos * ncyc > 10**6:
        raise ParameterError("n_positions × n_cycles", npos * ncyc, "must be at most 1000000 mesh phases")
    check_real("start_phase", start_phase, -1e6, 1e6, unit="cycles")
    lam = check_real("coupling_length", coupling_length, 0.0, 1.0, unit="m")
    floating = (len(halves) == 2) if floating is None else floating
    check_bool("floating", floating)
    if floating and len(halves) == 1:
        raise ParameterError("floating", True, "a single helix cannot float axially (no axial balance)")
    g = mesh.geometry
    sl0 = halves[0][1]
    dz = sl0.width
    force = torque / g.rb1
    share = check_real("bending_share", bending_share, 0.0, 1.0, lo_open=True, hi_open=True)
    # k_c = (λ/Δζ)² × plateau stiffness of one slice's bending layer (transverse): shear G = λ² c_b
    coupling = ((lam / dz) ** 2 * sl0.k_single * mesh.cb ** 2 / share, share) if lam > 0 else None

    phases = start_phase + np.arange(npos * ncyc) / npos
    P, S = len(phases), sl0.n_slices
    x, w, unl = np.zeros(P), np.zeros(P), np.zeros(P)
    unl_h = {h: np.zeros(P) for h, _ in halves}
    sf = {h: np.zeros((P, S)) for h, _ in halves}
    its = np.zeros(P, np.int64)
    pts_all = {k: [] for k in ("phase", "half", "slice", "pair", "u", "force", "gap", "lever")}
    for i, phi in enumerate(phases):
        pts = mesh.points(float(phi))
        if not pts.k.size:
            raise ParameterError("extension", extension, "no tooth pair lies in the contact window")
        x[i], w[i], p, its[i] = _solve_phase(pts, force, floating, coupling)
        mins = {}
        for ih, (h, _) in enumerate(halves):
            on = pts.half == ih
            sf[h][i] = np.bincount(pts.slice[on], weights=p[on], minlength=S)
            mins[h] = float((pts.gap[on] / pts.lever[on]).min()) if on.any() else math.inf
            unl_h[h][i] = mins[h]
        unl[i] = 0.5 * (mins["L"] + mins["R"]) if floating else min(mins.values())
        for key, val in (("phase", np.full(len(p), i)), ("half", pts.half), ("slice", pts.slice),
                         ("pair", pts.pair), ("u", pts.u), ("force", p), ("gap", pts.gap), ("lever", pts.lever)):
            pts_all[key].append(val)
    half_app = {h: x + sl.hand * mesh.tb * w for h, sl in halves}
    return LoadedContact(
        halves=tuple(h for h, _ in halves), mesh_phase=phases, approach=x, axial_shift=w,
        half_approach=half_app, unloaded=unl, unloaded_half=unl_h, slice_force=sf, zeta=sl0.zeta,
        points={k: np.concatenate(v) for k, v in pts_all.items()}, torque=float(torque), slice_width=dz,
        eps_alpha=g.eps_alpha, p_bt=g.p_bt, rb1=g.rb1, coupling_length=lam, extended_contact=mesh.extended,
        n_cycles=ncyc, iterations=its)


def k_h_alpha(result: LoadedContact, reference: LoadedContact) -> float:
    """Transverse load factor K_Hα [-]: the peak line load of ``result`` over that of ``reference`` (the same
    pair and torque without micro-geometry and deviations), with the face part K_Hβ divided out —
    K_Hα · K_Hβ = peak line load / error-free peak line load; both are 1 for error-free gears."""
    if reference.torque != result.torque:
        raise ParameterError("reference.torque", reference.torque, f"must equal the result's torque {result.torque}")
    return float(result.peak_line_load / reference.peak_line_load / result.k_h_beta())
