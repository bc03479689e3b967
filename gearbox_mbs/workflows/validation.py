"""Registry of the validation cases run by ``gearbox-mbs validate``.

Each case computes our value(s) with the library and compares them with an *independent* reference: a
published number, a closed form derived by hand, or a second method that shares no code with the first.
A case is a :class:`ValidationCase` (name, citation, metric, acceptance band, a ``compute`` function
returning a :class:`Comparison`); :func:`run_case` evaluates it into a :class:`CaseResult` and never
raises (a case that fails to compute is recorded with status ``"error"`` and its message).

Cases with ``full=True`` are only run with ``--full`` (or when named): they build an Exudyn gearbox or a
housing FE model. Library modules are imported inside the compute functions, so importing this registry
is cheap and does not import Exudyn (which stays behind :mod:`gearbox_mbs.mbs`).

The references and bands mirror the tests named in each case's ``where`` (``validation/README.md``,
"Cases"); a band is an absolute value in the case's unit or a relative one, stated with its reason.
"""

from __future__ import annotations

import contextlib
import io
import math
import time
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from gearbox_mbs.catalog.gearboxes import seed001_power_split, seed002_gearbox
from gearbox_mbs.catalog.gearboxes.seed002_gears import gear_pair
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.fem import housing as fh
from gearbox_mbs.fem.craig_bampton import reduce_housing
from gearbox_mbs.geometry.involute import pair_geometry
from gearbox_mbs.geometry.iso6336 import iso6336_stiffness
from gearbox_mbs.geometry.load_distribution import static_load_distribution
from gearbox_mbs.geometry.slices import HelixSlices, herringbone_slices
from gearbox_mbs.inputs.gears import GearPair, HelicalGear, ISO53_RACKS
from gearbox_mbs.inputs.scenario import Scenario
from gearbox_mbs.inputs.solver import SolverSettings
from gearbox_mbs.inputs.train import Shaft, ShaftSegment
from gearbox_mbs.post import signal as sig
from gearbox_mbs.post.signal import line_component
from gearbox_mbs.reduced.continuation import ContinuationSettings, continue_frc
from gearbox_mbs.reduced.harmonic_balance import FourierSeries, HarmonicBalance, PeriodicSystem
from gearbox_mbs.reduced.lumped_pair import LumpedPair
from gearbox_mbs.reduced.pair_models import SdofPairParameters
from gearbox_mbs.reduced.planetary import build_model, modal_analysis, StarTrainParameters
from gearbox_mbs.reduced.power_split import assemble, static_solution
from gearbox_mbs.reduced.time_sweep import sweep_rk4
from gearbox_mbs.simulation import Simulation

__all__ = ["Band", "Comparison", "ValidationCase", "CaseResult", "CASES", "ISO_TR_6336_30_EXAMPLE1",
           "case_names", "select_cases", "run_case"]


# ----------------------------------------------------------------------------------------- data types
@dataclass(frozen=True)
class Band:
    """Acceptance band: ``|ours − reference| ≤ value`` (``kind="abs"``, in ``unit``) or
    ``|ours/reference − 1| ≤ value`` (``kind="rel"``) for every compared value."""

    value: float
    kind: str = "rel"
    unit: str = "-"
    reason: str = ""

    def __post_init__(self):
        if self.kind not in ("abs", "rel"):
            raise ParameterError("kind", self.kind, "must be 'abs' or 'rel'")
        if not (self.value > 0 and math.isfinite(self.value)):
            raise ParameterError("value", self.value, "must be a positive finite band")

    def deviation(self, ours, reference) -> float:
        """Largest deviation of ``ours`` from ``reference`` in the band's measure (abs: [unit], rel: [-])."""
        a, r = np.asarray(ours, float), np.asarray(reference, float)
        d = np.abs(a - r) if self.kind == "abs" else np.abs(a / r - 1.0)
        return float(np.max(d)) if d.size else math.nan

    @property
    def text(self) -> str:
        """``±0.003 N/(mm·µm)``, ``±0.0002`` (dimensionless) or ``±1e-06 relative``."""
        if self.kind == "rel":
            return f"±{self.value:g} relative"
        return f"±{self.value:g}" + ("" if self.unit == "-" else f" {self.unit}")


@dataclass(frozen=True)
class Comparison:
    """What a case computed: our values, the reference values and one label per value (same order)."""

    ours: tuple
    reference: tuple
    labels: tuple

    def __post_init__(self):
        n = len(self.ours)
        if n == 0 or len(self.reference) != n or len(self.labels) != n:
            raise ValueError(f"comparison needs equally many values, references and labels (got {n}, "
                             f"{len(self.reference)}, {len(self.labels)})")


@dataclass(frozen=True)
class ValidationCase:
    """One validation case.

    Attributes
    ----------
    name : short unique id used by ``--cases``
    title : one-line description
    source : citation of the reference (publication, closed form, independent method)
    metric : what is compared
    band : acceptance band (unit and reason)
    compute : function without arguments returning a :class:`Comparison`
    full : only run with ``--full`` (slower: Exudyn gearbox, housing FE)
    where : tests/write-ups holding the same check
    """

    name: str
    title: str
    source: str
    metric: str
    band: Band
    compute: Callable[[], Comparison]
    full: bool = False
    where: str = ""

    def describe(self) -> dict:
        """Name, texts and band of the case as a JSON-ready dict (the fields a report row and ``--list``
        share; band value in ``unit`` or relative)."""
        b = self.band
        return {"name": self.name, "title": self.title, "source": self.source, "metric": self.metric,
                "unit": b.unit, "band": b.value, "band_kind": b.kind, "band_text": b.text, "band_reason": b.reason,
                "full": self.full, "where": self.where}


@dataclass(frozen=True)
class CaseResult:
    """Outcome of one case; ``status`` is ``"pass"``, ``"fail"`` or ``"error"`` (then ``message``)."""

    name: str
    title: str
    source: str
    metric: str
    unit: str
    band: float
    band_kind: str
    band_text: str
    status: str
    seconds: float
    band_reason: str = ""
    labels: tuple = ()
    ours: tuple = ()
    reference: tuple = ()
    deviation: float | None = None
    message: str = ""
    warnings: tuple = ()
    full: bool = False
    where: str = ""

    @property
    def passed(self) -> bool:
        return self.status == "pass"

    def as_dict(self) -> dict:
        """JSON-ready dict (numbers in the case's unit, ``band`` in that unit or relative; a non-finite
        number becomes ``None`` so that the JSON stays standard)."""
        def num(v):
            return v if v is not None and math.isfinite(v) else None
        return {"name": self.name, "title": self.title, "source": self.source, "metric": self.metric,
                "unit": self.unit, "labels": list(self.labels), "ours": [num(v) for v in self.ours],
                "reference": [num(v) for v in self.reference], "deviation": num(self.deviation), "band": self.band,
                "band_kind": self.band_kind, "band_text": self.band_text, "band_reason": self.band_reason,
                "status": self.status,
                "message": self.message, "warnings": list(self.warnings), "seconds": self.seconds,
                "full": self.full, "where": self.where}


def _cmp(ours, reference, labels) -> Comparison:
    return Comparison(tuple(float(v) for v in ours), tuple(float(v) for v in reference), tuple(labels))


# ------------------------------------------------------------------------------- shared parameter sets
#: ISO/TR 6336-30:2017, Example 1 (helical pair, m_n 8 mm): published c′th, c′, c_γα, c_γβ [N/(mm·µm)],
#: given to 3 decimals from rounded intermediates (ε_α = 1.549)
ISO_TR_6336_30_EXAMPLE1 = {"c_prime_th": 17.856, "c_prime": 12.370, "c_gamma_alpha": 17.465, "c_gamma_beta": 14.845}


def _iso_example1_pair():
    """ISO/TR 6336-30 Example 1: z 17/103, m_n 8 mm, β 15.8°, b 100 mm, a 500 mm, x 0.145/0, rack D."""
    ha, hf, rho = ISO53_RACKS["D"]
    kw = dict(normal_module=0.008, helix_angle=math.radians(15.8), face_width=0.100, addendum_coef=ha,
              dedendum_coef=hf, root_radius_coef=rho)
    return GearPair(HelicalGear(17, hand=1, profile_shift=0.145, **kw), HelicalGear(103, hand=-1, **kw),
                    center_distance=0.500)


def _seed002_pair(face_width: float | None = None):
    """Seed 002/003 pair (gearbox_mbs.catalog.gearboxes.seed002_gears), optionally with another face width [m]."""
    from dataclasses import replace

    pair = gear_pair()
    if face_width is None:
        return pair
    return GearPair(replace(pair.pinion, face_width=face_width), replace(pair.gear, face_width=face_width),
                    name=pair.name)


def _beta_b(pair) -> float:
    """Base helix angle from sin β_b = sin β cos α_n (ISO 21771), written out for the references [rad]."""
    p = pair.pinion
    return math.asin(math.sin(p.helix_angle) * math.cos(p.normal_pressure_angle))


# ------------------------------------------------------------------------------------------ geometry
def _iso6336_example1() -> Comparison:
    s = iso6336_stiffness(_iso_example1_pair(), torque=9000.0)
    keys = ("c_prime_th", "c_prime", "c_gamma_alpha", "c_gamma_beta")
    return _cmp([getattr(s, k) for k in keys], [ISO_TR_6336_30_EXAMPLE1[k] for k in keys],
                ["c'th", "c'", "c_gamma_alpha", "c_gamma_beta"])


def path_of_contact_by_construction(z1: int, z2: int, a: float, db1: float, da1: float, da2: float,
                                    internal: bool = False) -> float:
    """Length [m] of the line of action inside the tip circles, by intersecting circles (no ISO formula).

    Pinion centre at the origin, pitch point P = (r_w1, 0) with r_w1 = a z1/(z2 ± z1) (the centre distance
    ``a`` [m] splits in the tooth ratio), gear centre on the x axis; the line of action through P is tangent
    to the base circle (cos α_wt = r_b1/r_w1). The active path is the piece around P that lies inside the
    pinion tip circle and inside the gear tip circle (external) or outside the ring tip circle (internal).
    ``z1``, ``z2`` tooth numbers [-]; ``db1`` pinion base diameter [m]; ``da1``, ``da2`` tip diameters [m]
    (of a ring: its inner tip diameter). No interference in the cases used (the path stays between the
    tangent points of the base circles).
    """
    rw1 = a * z1 / ((z2 - z1) if internal else (z2 + z1))
    alpha = math.acos(db1 / (2 * rw1))
    p = np.array([rw1, 0.0])
    t = np.array([-math.sin(alpha), math.cos(alpha)])
    c2 = np.array([-a if internal else a, 0.0])  # a ring surrounds the pinion: its centre lies behind it

    def roots(centre, r):
        # |P + s t − centre|² = r²  →  s² + 2 s t·d + |d|² − r² = 0
        d = p - centre
        b, c = 2 * t @ d, d @ d - r * r
        disc = math.sqrt(b * b - 4 * c)
        return (-b - disc) / 2, (-b + disc) / 2

    lo1, hi1 = roots(np.zeros(2), da1 / 2)
    lo2, hi2 = roots(c2, da2 / 2)
    if not internal:
        return min(hi1, hi2) - max(lo1, lo2)
    # P lies outside the ring tip circle: keep the side of the chord that holds s = 0
    lo, hi = (lo1, min(hi1, lo2)) if lo2 > 0 else (max(lo1, hi2), hi1)
    return hi - lo


def _path_of_contact() -> Comparison:

    def pair(z1, z2, beta_deg, x1=0.0, x2=0.0, internal=False):
        kw = dict(normal_module=0.004, helix_angle=math.radians(beta_deg), face_width=0.04)
        return GearPair(HelicalGear(z1, hand=1, profile_shift=x1, **kw),
                        HelicalGear(z2, hand=1 if internal else -1, profile_shift=x2, internal=internal, **kw))

    cases = {"25/32 β26°": pair(25, 32, 26), "17/103 β15.8° x0.145": pair(17, 103, 15.8, x1=0.145),
             "20/40 spur": pair(20, 40, 0.0), "32/100 internal β23.9°": pair(32, 100, 23.9, internal=True),
             "21/60 β12° x0.3/0.2": pair(21, 60, 12, x1=0.3, x2=0.2)}
    ours, ref = [], []
    for p in cases.values():
        g = pair_geometry(p)
        ours.append(g.g_alpha)
        ref.append(path_of_contact_by_construction(p.pinion.teeth, p.gear.teeth, g.center_distance, g.db1, g.da1,
                                                   g.da2, internal=g.internal))
    return _cmp(ours, ref, list(cases))


def _slice_mean_stiffness() -> Comparison:
    pair = _seed002_pair()
    iso = iso6336_stiffness(pair)
    # ISO c_γα b is transverse; slices act along the tooth normal: k_n = c_γα b / cos²β_b [N/m]
    k_ref = iso.c_gamma_alpha * pair.mesh_face_width * 1e3 * 1e6 / math.cos(_beta_b(pair)) ** 2
    phi = (np.arange(2000) + 0.5) / 2000  # midpoint rule over one mesh cycle
    variants = {"40 slices smooth": (40, "smooth"), "7 slices smooth": (7, "smooth"),
                "12 slices constant": (12, "constant")}
    ours = [HelixSlices.from_pair(pair, n, shape=s).total(phi).mean() for n, s in variants.values()]
    return _cmp(ours, [k_ref] * len(ours), list(variants))


def _slice_peak_to_peak() -> Comparison:
    mn, beta = 0.025, math.radians(26.0)
    ours, ref, labels = [], [], []
    for eb in (0.5, 1.0, 1.37, 2.0, 2.6):
        sl = HelixSlices.from_pair(_seed002_pair(eb * math.pi * mn / math.sin(beta)), 24, shape="constant")
        ea = sl.geometry.eps_alpha
        w, d = eb % 1.0, ea % 1.0
        ref.append((min(w, d) - max(0.0, w + d - 1.0)) / (ea * eb))
        ours.append(np.ptp(sl.total(np.linspace(0, 1, 8001))) / sl.k_mean)
        labels.append(f"eps_beta={eb:g}")
    return _cmp(ours, ref, labels)


def _static_approach() -> Comparison:
    pair = _seed002_pair()
    halves = herringbone_slices(pair, 24, shape="smooth")
    torque = 560e3 * 25 / 32  # seed 002: 560 kN·m on the output → pinion torque [N·m]
    res = static_load_distribution(halves, torque)
    bb = _beta_b(pair)
    rb1 = pair.pinion.teeth * pair.pinion.normal_module / (2 * math.cos(pair.pinion.helix_angle)) * \
        math.cos(math.atan(math.tan(pair.pinion.normal_pressure_angle) / math.cos(pair.pinion.helix_angle)))
    f_n = torque / (rb1 * math.cos(bb))
    # rigid approach: δ = cos β_b x on every slice, Σ k δ = F_n → x = F_n / (2 k_mean cos β_b) [m]
    return _cmp([res.approach, res.total_force], [f_n / (2 * halves[0].k_mean * math.cos(bb)), f_n],
                ["approach x [m]", "total normal force [N]"])


# --------------------------------------------------------------------------------- reduced: the pair
def _duffing_system(zeta, gamma, force):
    """x'' + 2ζx' + x + γx³ = F cos τ through the generic periodic system (cubic law, k = γ)."""
    return PeriodicSystem(M=[[1.0]], C=[[2 * zeta]], K=[[1.0]], W=[[1.0]], k=FourierSeries.from_harmonics(gamma),
                          e=FourierSeries.zeros(1), b=FourierSeries.zeros(1),
                          F=FourierSeries.from_harmonics(0.0, [force]), c_mesh=[0.0], nonlinearity="cubic")


def _hb_linear_frf() -> Comparison:
    zeta, fm, fa = 0.05, 2.0, 0.05  # |dynamic part| ≤ fa/(2ζ) = 0.5 < fm: the teeth never separate
    hb = HarmonicBalance(SdofPairParameters(zeta=zeta, f_mean=fm, f_alt=fa).system(), 7)
    oms = (0.5, 0.97, 1.5)
    ours = []
    for om in oms:
        X, info = hb.solve(om)
        if not info["converged"]:
            raise RuntimeError(f"harmonic balance did not converge at Omega = {om}")
        ours.append(hb.harmonic_amplitudes(X)[0, 1])
    ref = [fa / abs(1 - om ** 2 + 2j * zeta * om) for om in oms]
    return _cmp(ours, ref, [f"Omega={om:g}" for om in oms])


def _duffing_peak(zeta, gamma, force):
    """Peak of the first-order Duffing response a²[(1 − Ω² + ¾γa²)² + (2ζΩ)²] = F² (hand derivation):
    ∂/∂Ω = 0 gives 1 − Ω² + ¾γa² = 2ζ², hence 3ζ²γ a⁴ + 4ζ²(1 − ζ²) a² − F² = 0 → (a_pk, Ω_pk)."""
    qa, qb = 3 * zeta ** 2 * gamma, 4 * zeta ** 2 * (1 - zeta ** 2)
    a2 = (-qb + math.sqrt(qb * qb + 4 * qa * force ** 2)) / (2 * qa)
    return math.sqrt(a2), math.sqrt(1 - 2 * zeta ** 2 + 0.75 * gamma * a2)


def _duffing_backbone() -> Comparison:
    zeta, gamma = 0.05, 0.1
    ours, ref, labels = [], [], []
    for force in (0.1, 0.2, 0.3):
        hb = HarmonicBalance(_duffing_system(zeta, gamma, force), 1)
        br = continue_frc(hb, 0.8, 1.5, settings=ContinuationSettings(max_domega=0.001))
        if br.status != "ok":
            raise RuntimeError(f"continuation ended with status {br.status!r} at F = {force}")
        a_pk, om_pk = _duffing_peak(zeta, gamma, force)
        ours.append(max(hb.harmonic_amplitudes(x)[0, 1] for x in br.X))
        ref.append(a_pk)
        labels.append(f"a_peak F={force:g} (Omega_pk={om_pk:.4f})")
    return _cmp(ours, ref, labels)


def _duffing_fold_frequencies(zeta, gamma, force, lo, hi) -> list:
    """Ω of the folds of the first-order Duffing response: the cubic in u = a²,
    (9/16)γ²u³ + (3/2)γσu² + (σ² + 4ζ²Ω²)u − F² = 0 (σ = 1 − Ω²), has a double root where its
    discriminant vanishes; roots bracketed on a grid over [lo, hi] and refined by brentq."""
    from scipy.optimize import brentq

    def disc(om):
        s = 1 - om * om
        a, b, c, d = 9 / 16 * gamma ** 2, 1.5 * gamma * s, s * s + 4 * zeta ** 2 * om * om, -force ** 2
        return 18 * a * b * c * d - 4 * b ** 3 * d + b * b * c * c - 4 * a * c ** 3 - 27 * a * a * d * d

    grid = np.linspace(lo, hi, 4001)
    v = np.array([disc(o) for o in grid])
    return [brentq(disc, grid[i], grid[i + 1], xtol=1e-13) for i in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))]


def _duffing_folds() -> Comparison:
    zeta, gamma = 0.05, 0.1
    ours, ref, labels = [], [], []
    for force in (0.2, 0.3):
        hb = HarmonicBalance(_duffing_system(zeta, gamma, force), 1)
        br = continue_frc(hb, 0.5, 2.5, settings=ContinuationSettings(max_domega=0.002))
        exact = _duffing_fold_frequencies(zeta, gamma, force, 0.5, 2.5)
        folds = sorted(f["omega"] for f in br.folds)
        if len(folds) != len(exact):
            raise RuntimeError(f"F = {force}: {len(folds)} folds found, the first-order solution has {len(exact)}")
        if len(exact) != 2:
            raise RuntimeError(f"F = {force}: the first-order solution has {len(exact)} folds, expected 2")
        ours += folds
        ref += exact
        # the down sweep jumps up at the left fold, the up sweep falls off at the right one
        labels += [f"jump-up F={force:g}", f"jump-down F={force:g}"]
    return _cmp(ours, ref, labels)


def _rk4_vs_hb() -> Comparison:
    hb = HarmonicBalance(SdofPairParameters().system(), 11)
    oms = (0.5, 1.2)  # single-valued frequencies (one attractor), the seed 000 single-mesh pair
    sw = sweep_rk4(hb.system, oms, steps_per_period=128, n_transient=60)
    ref = []
    for om in oms:
        X, info = hb.solve(om)
        if not info["converged"]:
            raise RuntimeError(f"harmonic balance did not converge at Omega = {om}")
        ref.append(hb.amplitude(X))
    if np.max(sw.period_defect) > 1e-3:
        raise RuntimeError(f"RK4 did not settle on a period-1 orbit (period defect {np.max(sw.period_defect):.2g})")
    return _cmp(sw.amplitude, ref, [f"max delta Omega={om:g}" for om in oms])


# --------------------------------------------------------------------------- reduced: star planetary
def _star_base(p):
    """(cos β_b [-], base radius r_b(z) [m]) of the star train's gears, written out from the parameters:
    tan α_t = tan α_n / cos β, tan β_b = tan β cos α_t, r_b = m_n z cos α_t / (2 cos β)."""
    at = math.atan(math.tan(p.alpha_n) / math.cos(p.beta))
    cb = math.cos(math.atan(math.tan(p.beta) * math.cos(at)))
    return cb, lambda z: p.module_n * z * math.cos(at) / (2 * math.cos(p.beta))


def _star_train_physical_frequencies(p) -> np.ndarray:
    """Elastic frequencies [Hz] of the physical torsional star train, written out here from the parameters
    (not from the model builder): y = r_b θ (all angles in one sense), masses I/r_b² [kg]; every planet has a
    sun mesh δ = (y_s + y_p) cos β_b and a ring mesh δ = (y_r − y_p) cos β_b of stiffness k_mean [N/m]
    (external pair: rolling gives r_bs θ_s = −r_bp θ_p; internal: r_bp θ_p = r_br θ_r). The one zero
    eigenvalue (rigid rotation of the train) is dropped."""
    from scipy.linalg import eigh
    cb, rb = _star_base(p)
    n = p.n_planets
    m = np.array([p.inertia_sun / rb(p.z_sun) ** 2] + [p.inertia_planet / rb(p.z_planet) ** 2] * n
                 + [p.inertia_ring / rb(p.z_ring) ** 2])
    K = np.zeros((n + 2, n + 2))
    for i in range(n):
        for row in ({0: 1.0, 1 + i: 1.0}, {n + 1: 1.0, 1 + i: -1.0}):   # sun mesh, ring mesh of planet i
            b = np.zeros(n + 2)
            for j, s in row.items():
                b[j] = s * cb
            K += p.k_mean * np.outer(b, b)
    w2 = eigh(K, np.diag(m), eigvals_only=True)
    return np.sqrt(np.abs(w2[1:])) / (2 * math.pi)


def _planetary_modes() -> Comparison:
    p = StarTrainParameters()
    f = modal_analysis(build_model(p)).frequencies_hz
    return _cmp(f, _star_train_physical_frequencies(p), [f"f{i + 1}" for i in range(len(f))])


def _planet_mode() -> Comparison:
    ours, ref, labels = [], [], []
    for n in (3, 4, 5):
        p = StarTrainParameters(n_planets=n)
        f = modal_analysis(build_model(p)).frequencies_hz
        # the planet mode is the frequency of multiplicity N − 1 (sun and ring at rest)
        rep = [v for v in f if np.sum(np.abs(f - v) < 1e-9 * v) == n - 1]
        if not rep:
            raise RuntimeError(f"N = {n}: no frequency of multiplicity {n - 1} in {f}")
        ours.append(rep[0])
        # Lin & Parker (1999): sun and ring still, each planet on its two meshes in parallel:
        # ω² = 2 k cos²β_b r_bp² / I_p
        cb, rb = _star_base(p)
        ref.append(math.sqrt(2 * p.k_mean * cb ** 2 * rb(p.z_planet) ** 2 / p.inertia_planet) / (2 * math.pi))
        labels.append(f"N={n}")
    return _cmp(ours, ref, labels)


# ----------------------------------------------------------------------------- reduced: power split
def _power_split_statics() -> Comparison:
    model = seed001_power_split.lumped_model()
    st = static_solution(model)
    g = pair_geometry(seed001_power_split.pairs()["G2-G3"])  # G3 is the input pinion of this pair
    # two paths, two helices each, floating input: every half carries T_in / (4 r_b3 cos β_b) [N]
    f_ref = seed001_power_split.INPUT_TORQUE / (4 * g.rb1 * math.cos(g.beta_b))
    labels = [f"{p}.{h}" for p, h in assemble(model).labels]
    return _cmp([st.mesh_force[tuple(lab.split("."))] for lab in labels], [f_ref] * len(labels), labels)


# ------------------------------------------------------------------------------------------- signal
def _spectrum_refined_peak() -> Comparison:
    fs, n, amp = 5000.0, 10000, 3.0
    df = fs / n
    t = np.arange(n) / fs
    ours, labels = [], []
    for off in (0.0, 0.13, 0.37, 0.5):
        x = amp * np.cos(2 * np.pi * (251.0 + off * df) * t - 1.1)
        (p,) = sig.find_peaks(sig.amplitude_spectrum(x, fs, "hann"), n_peaks=1)
        ours.append(p.amplitude)
        labels.append(f"offset {off:g} bin")
    return _cmp(ours, [amp] * len(ours), labels)


# ------------------------------------------------------------------------------------- Exudyn (mbs/)
def _uniform_shaft():
    return Shaft("s", (0.0, 0.0), (ShaftSegment(0.0, 1.75, 0.34),), n_elements=40)


def _bending_pairs(f) -> np.ndarray:
    """Bending frequencies: the x/y degenerate pairs of a round shaft's spectrum [Hz]."""
    return np.unique(np.round([v for v in f if np.sum(np.isclose(f, v, rtol=1e-6)) == 2], 6))


def _shaft_pinned() -> Comparison:
    from gearbox_mbs.mbs.modal import shaft_frequencies, timoshenko_pinned
    sh = _uniform_shaft()
    bending = _bending_pairs(shaft_frequencies(sh, supports=(0.0, sh.length), n_modes=10))[:3]
    return _cmp(bending, [timoshenko_pinned(sh, k + 1) for k in range(len(bending))],
                [f"mode {k + 1}" for k in range(len(bending))])


def _shaft_free() -> Comparison:
    from gearbox_mbs.mbs.modal import shaft_frequencies, timoshenko_fe
    sh = _uniform_shaft()
    bending = _bending_pairs(shaft_frequencies(sh, supports=(), n_modes=12))[:3]
    return _cmp(bending, timoshenko_fe(sh, 400, "free")[:len(bending)], [f"mode {k + 1}" for k in range(len(bending))])


def _gearbox_statics() -> Comparison:
    gb = seed002_gearbox.gearbox(input_elements=8, output_elements=8, slices_per_half=4, friction=0.0, stiffness_shape="mean")
    sc = Scenario(name="static", torque_ramp_s=0.03, t_end=0.1, steady_start=0.06,
                  solver=SolverSettings(jacobian_every_step=True, compiled=False))
    res = Simulation(gb, sc, quiet=True).run()
    if res.status != "ok":
        raise RuntimeError(f"simulation status {res.status!r}")
    g = pair_geometry(gb.gear_pair(gb.meshes[0]))
    f_ref = sc.torque / (2 * g.rb2 * math.cos(g.beta_b))  # per half, along the tooth normal [N]
    return _cmp([res.mean(f"mesh_force.pinion-gear.{h}") for h in "LR"], [f_ref, f_ref], ["half L", "half R"])


def rigid_limit_runs():
    """The rigid-limit pair of runs: the Exudyn seed 002 gearbox with very stiff, light shafts and very stiff
    bearings, and the independent lumped torsional pair fed the same slice stiffness functions. Returns
    (results, lumped reference dict, built model); used by the ``rigid-limit`` case and its test."""
    import dataclasses

    # shafts 50× stiffer and 80× lighter (torsional modes far above the mesh), bearings 1000× stiffer
    mat = dataclasses.replace(seed002_gearbox.STEEL, youngs_modulus=9.9e12, density=100.0)
    gb = seed002_gearbox.gearbox(input_elements=6, output_elements=6, slices_per_half=4, friction=0.0, shaft_material=mat,
                      bearing_scale=1000.0, shaft_damping_beta=0.0)
    sc = Scenario(torque_ramp_s=0.03, t_end=0.1, solver=SolverSettings(jacobian_every_step=True, compiled=False))
    sim = Simulation(gb, sc, quiet=True)
    model = sim.build()
    res = sim.run()
    if res.status != "ok":
        raise RuntimeError(f"simulation status {res.status!r}")
    pair = gb.gear_pair(gb.meshes[0])
    g = pair_geometry(pair)
    laws = [h.law for h in model.half_meshes]
    lp = LumpedPair(model.info["J_polar"]["input"], model.info["J_polar"]["output"], g.rb1, g.rb2, g.beta_b,
                    pair.pinion.teeth, pair.gear.teeth,
                    [(lambda p, L=L: L.stiffness(p)[0].sum()) for L in laws], [L.damping_ratio_coef for L in laws],
                    laws[0].half_backlash, model.info["drive_kp"], model.info["drive_kd"],
                    lambda t: (*sc.drive_reference(t), 0.0), sc.load_torque)
    ref = lp.simulate(sc.t_end, 1e-4, rtol=1e-7, max_step=1e-3)
    return res, ref, model


def _rigid_limit() -> Comparison:
    res, ref, model = rigid_limit_runs()
    t0, fm = 0.06, model.mesh_frequency
    dte = 0.5 * (res["dte.pinion-gear.L"] + res["dte.pinion-gear.R"])
    force = res["mesh_force.pinion-gear.L"] + res["mesh_force.pinion-gear.R"]
    ours = [abs(line_component(res.time, dte, fm, t0)), abs(line_component(res.time, force, fm, t0))]
    refs = [abs(line_component(ref["time"], ref["dte"], fm, t0)),
            abs(line_component(ref["time"], ref["force"].sum(1), fm, t0))]
    return _cmp(ours, refs, ["DTE at GMF [m]", "mesh force at GMF [N]"])


def _housing_reduction() -> Comparison:
    mesh = fh.load_tet_mesh("coarse")
    red = reduce_housing(mesh, n_modes=30, cache_dir=None)  # from scratch: no cache dependence
    f_full = fh.full_fe_frequencies(mesh, n=10, centres=red.interface_centres)
    return _cmp(red.f_reduced_hz[:10], f_full, [f"mode {k + 1}" for k in range(10)])


# ----------------------------------------------------------------------------------------- registry
_ISO_UNIT = "N/(mm·µm)"

CASES: dict[str, ValidationCase] = {c.name: c for c in (
    ValidationCase(
        "iso6336-example1", "ISO 6336-1 method B mesh stiffness",
        "ISO/TR 6336-30:2017 Example 1 (m_n 8 mm, z 17/103, β 15.8°, rack D, T1 9000 N·m)",
        "c′th, c′, c_γα, c_γβ", Band(0.003, "abs", _ISO_UNIT, "published to 3 decimals from rounded intermediates"),
        _iso6336_example1, where="tests/geometry/test_iso6336.py"),
    ValidationCase(
        "path-of-contact", "length of path of contact g_α (ISO 21771)",
        "geometric construction: line of action ∩ tip circles (external, spur, internal, shifted)",
        "g_α", Band(1e-10, "rel", "m", "both exact; round-off only"), _path_of_contact, where="tests/geometry/test_involute.py"),
    ValidationCase(
        "slice-mean-stiffness", "thin-slice mesh stiffness: cycle mean",
        "closed form k_n = c_γα b / cos²β_b (ISO 6336-1 c_γα, tooth-normal projection), seed 002 pair",
        "mean of Σ k_j over one mesh cycle", Band(1e-6, "rel", "N/m", "2000-point midpoint rule on a periodic function"),
        _slice_mean_stiffness, where="tests/geometry/test_slices.py"),
    ValidationCase(
        "slice-peak-to-peak", "thin-slice mesh stiffness: fluctuation vs overlap ratio",
        "closed form p2p/k_mean = [min(w, d) − max(0, w + d − 1)]/(ε_α ε_β), w = frac ε_β, d = frac ε_α",
        "p2p/k_mean of one helix (rectangular single-pair shape)",
        Band(2e-4, "abs", "-", "piecewise-linear total sampled at 1/8000 cycle"), _slice_peak_to_peak,
        where="tests/geometry/test_slices.py"),
    ValidationCase(
        "static-approach", "static load distribution of the perfect seed 002 pair",
        "closed form: F_n = T1/(r_b1 cos β_b), x = F_n/(2 k_mean cos β_b)",
        "rigid approach x; total normal force", Band(1e-9, "rel", "m, N", "linear complementarity solve, round-off"),
        _static_approach, where="tests/geometry/test_load_distribution.py"),
    ValidationCase(
        "hb-linear-frf", "harmonic balance, no-impact single-mesh pair",
        "linear FRF f_a/|1 − Ω² + 2iζΩ| (ζ 0.05, f_m 2, f_a 0.05: the teeth never separate)",
        "first-harmonic amplitude of δ", Band(1e-7, "abs", "-", "corrector tolerance 1e-9 × amplification 1/(2ζ)"),
        _hb_linear_frf, where="tests/reduced/test_harmonic_balance.py"),
    ValidationCase(
        "duffing-backbone", "harmonic balance + continuation, Duffing oscillator (ζ 0.05, γ 0.1)",
        "first-order Duffing peak: 3ζ²γa⁴ + 4ζ²(1 − ζ²)a² = F², Ω² = 1 − 2ζ² + ¾γa² (hand derivation)",
        "peak amplitude for F = 0.1, 0.2, 0.3", Band(1e-3, "rel", "-", "branch sampled at ΔΩ ≤ 1e-3 (measured ≤ 4e-5)"),
        _duffing_backbone, where="tests/reduced/test_harmonic_balance.py"),
    ValidationCase(
        "duffing-folds", "harmonic balance + continuation: jump frequencies of the Duffing oscillator",
        "first-order Duffing response: double root of the cubic in a² (discriminant = 0)",
        "fold frequencies Ω for F = 0.2, 0.3",
        Band(1e-3, "abs", "-", "fold = vertex of a parabola through points ≤ 0.002 apart in Ω (measured 3.05e-4)"),
        _duffing_folds, where="tests/reduced/test_harmonic_balance.py"),
    ValidationCase(
        "rk4-vs-hb", "fixed-step RK4 (numba) vs harmonic balance, pair with tooth separation",
        "harmonic balance N = 11 (independent method), seed 000 single-mesh pair at Ω 0.5 and 1.2",
        "max δ on the settled period-1 orbit", Band(0.01, "rel", "-", "the required HB/RK agreement"),
        _rk4_vs_hb, where="tests/reduced/test_pair_models.py"),
    ValidationCase(
        "planetary-modes", "star planetary train (seed 004): modal frequencies",
        "independent eigen-solve of the physical 5-DOF K y = ω² M y, written out from the parameters "
        "(rigid mode removed)",
        "elastic natural frequencies (reduced coordinates)", Band(1e-9, "rel", "Hz", "two exact eigen-solves"),
        _planetary_modes, where="tests/reduced/test_planetary.py"),
    ValidationCase(
        "planet-mode", "star planetary train: planet mode of multiplicity N − 1",
        "closed form ω² = 2 k cos²β_b r_bp²/I_p (Lin & Parker 1999: sun and ring at rest)",
        "planet-mode frequency for N = 3, 4, 5", Band(1e-9, "rel", "Hz", "exact; eigen-solver round-off"),
        _planet_mode, where="tests/reduced/test_planetary.py"),
    ValidationCase(
        "power-split-statics", "seed 001 five-gear power split: static mesh forces",
        "closed form: two paths × two helices share T_in: F_n = T_in/(4 r_b3 cos β_b) per half",
        "static normal force of every helix half", Band(1e-9, "rel", "N", "linear static solve, round-off"),
        _power_split_statics, where="tests/reduced/test_power_split.py"),
    ValidationCase(
        "spectrum-refined-peak", "amplitude spectrum: Hann peak refined between bins",
        "synthetic tone of amplitude 3 at 251 Hz + 0…0.5 bin",
        "refined peak amplitude", Band(1e-5, "rel", "signal unit", "leakage of the negative-frequency image"),
        _spectrum_refined_peak, where="tests/post/test_signal.py"),
    ValidationCase(
        "shaft-pinned-timoshenko", "Exudyn beam shaft (40 elements), pinned–pinned",
        "Timoshenko closed form (Han, Benaroya & Wei, JSV 225 (1999) 935)",
        "first three bending frequencies",
        Band(0.01, "rel", "Hz", "linear elements O(h²): measured +0.07/+0.26/+0.51 % (modes 1–3)"),
        _shaft_pinned, where="tests/mbs/test_builder.py"),
    ValidationCase(
        "shaft-free-timoshenko", "Exudyn beam shaft (40 elements), free–free",
        "independent fine-mesh (400 el.) planar Timoshenko FE, itself checked against the closed form",
        "first three bending frequencies",
        Band(0.01, "rel", "Hz", "40 linear SE(3) elements: measured +0.09/+0.29/+0.55 % (modes 1–3)"),
        _shaft_free, full=True, where="tests/mbs/test_builder.py"),
    ValidationCase(
        "gearbox-statics", "Exudyn seed 002 gearbox, constant mesh stiffness, rigid housing",
        "torque balance: F_n = T/(2 r_b2 cos β_b) per helix half",
        "mean mesh force per half", Band(0.01, "rel", "N", "0.06–0.1 s window still holds a little ramp transient"),
        _gearbox_statics, full=True, where="tests/mbs/test_builder.py, validation/gearbox_exudyn.md"),
    ValidationCase(
        "rigid-limit", "Exudyn gearbox with near-rigid shafts and bearings",
        "independent lumped torsional pair (scipy) fed the same slice stiffness",
        "GMF amplitude of DTE and of the mesh force", Band(0.02, "rel", "m, N", "line amplitude over 10 mesh periods"),
        _rigid_limit, full=True, where="tests/mbs/test_rigid_limit.py"),
    ValidationCase(
        "housing-reduction", "Craig–Bampton housing (coarse mesh, linear tet4 elements, 30 modes)",
        "full FE of the same mesh (shift-invert eigsh), base clamped, seats RBE2",
        "first 10 elastic frequencies", Band(0.01, "rel", "Hz", "reduction error only"),
        _housing_reduction, full=True, where="tests/fem/test_housing.py, validation/housing.md"),
)}


# -------------------------------------------------------------------------------------- selection/run
def case_names(full: bool = False) -> list[str]:
    """Names of the default cases, or of all cases with ``full``."""
    return [n for n, c in CASES.items() if full or not c.full]


def select_cases(names=None, full: bool = False) -> list[ValidationCase]:
    """The cases to run: ``names`` (comma-separated string or sequence, order kept, duplicates dropped;
    full-only cases may be named) or the default set (all with ``full``).

    Raises
    ------
    ParameterError
        (a ValueError) naming ``--cases``, the unknown value and the valid names.
    """
    if names is None:
        return [CASES[n] for n in case_names(full)]
    items = [s.strip() for s in (names.split(",") if isinstance(names, str) else names)]
    items = [s for s in items if s]
    if not items:
        raise ParameterError("--cases", names, f"give at least one case name; valid: {', '.join(CASES)}")
    unknown = [s for s in items if s not in CASES]
    if unknown:
        raise ParameterError("--cases", ",".join(unknown), f"unknown case name; valid: {', '.join(CASES)}")
    return [CASES[n] for n in dict.fromkeys(items)]


def run_case(case: ValidationCase) -> CaseResult:
    """Evaluate ``case``: compute, compare with the band, time it. Never raises on a case failure
    (an exception becomes ``status="error"`` with its message); library stdout is swallowed so that
    ``--json`` output stays one object."""
    band, base = case.band, case.describe()
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("always")
        try:
            cmp = case.compute()
            err = None
        except Exception as exc:  # noqa: BLE001 — any failure of a case is reported, not raised
            cmp, err = None, f"{type(exc).__name__}: {exc}".splitlines()[0]
    seconds = time.perf_counter() - t0
    warned = tuple(dict.fromkeys(f"{w.category.__name__}: {str(w.message).splitlines()[0]}" for w in caught))
    if err is not None:
        return CaseResult(**base, status="error", seconds=seconds, message=err, warnings=warned)
    dev = band.deviation(cmp.ours, cmp.reference)
    ok = math.isfinite(dev) and dev <= band.value
    return CaseResult(**base, status="pass" if ok else "fail", seconds=seconds, labels=cmp.labels, ours=cmp.ours,
                      reference=cmp.reference, deviation=dev, warnings=warned,
                      message="" if ok else f"deviation {dev:.3g} outside {band.text}")

