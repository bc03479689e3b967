"""Random excitation: one truncated-normal draw per mesh cycle of damping, power, speed or backlash.

Draws for cell ``c`` come from ``numpy.random.default_rng([seed, c])``, so a map gives the same numbers
whatever its chunking or resumption. Methods:

- ``"normal"``: exact truncated normal by rejection of ``Generator.standard_normal`` (redraw outside
  [lo, hi], the seed's "regenerate until inside" rule);
- ``"scipy"``: ``scipy.stats.truncnorm`` inverse-CDF sampling with the same generator;
- ``"clt12"``: the seed's approximation ξ = Σ₁¹² U_i − 6, also redrawn outside [lo, hi].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearbox_mbs.errors import ParameterError, check_choice, check_int, check_real

__all__ = ["RandomSpec", "draw", "draw_cells", "SEED_CASES", "centred_case",
           "CENTRED_LIMITS"]


@dataclass(frozen=True)
class RandomSpec:
    """A randomly fluctuating parameter.

    Parameters
    ----------
    parameter : "zeta" [-], "power" [W], "speed" [r/min] or "backlash" (dimensionless b0/L) [-]
    mean, std : mean and standard deviation (parameter unit)
    lo, hi : truncation limits (parameter unit; default mean ∓ 3 std)
    method : "normal", "scipy" or "clt12"
    seed : random seed (recorded)
    """

    parameter: str
    mean: float
    std: float
    lo: float | None = None
    hi: float | None = None
    method: str = "normal"
    seed: int = 0

    def __post_init__(self):
        check_choice("parameter", self.parameter, ("zeta", "power", "speed", "backlash"))
        check_real("mean", self.mean, 0.0, None, lo_open=True)
        check_real("std", self.std, 0.0, None)
        check_choice("method", self.method, ("normal", "scipy", "clt12"))
        check_int("seed", self.seed, 0)
        lo, hi = self.limits
        if not lo <= self.mean <= hi or lo <= 0.0:
            raise ParameterError("lo/hi", (lo, hi), f"must satisfy 0 < lo <= mean = {self.mean} <= hi")

    @property
    def limits(self) -> tuple[float, float]:
        lo = self.mean - 3.0 * self.std if self.lo is None else float(self.lo)
        hi = self.mean + 3.0 * self.std if self.hi is None else float(self.hi)
        return lo, hi


#: seed 004's random cases (power in W)
SEED_CASES = {
    "zeta-2e-4": RandomSpec("zeta", 0.1, 0.0002, 0.0994, 0.1006),
    "zeta-4e-4": RandomSpec("zeta", 0.1, 0.0004, 0.0988, 0.1012),   # limits not given by the seed: ±3σ
    "power": RandomSpec("power", 3.2e6, 3e3, 3.19e6, 3.21e6),
    "speed": RandomSpec("speed", 9000.0, 3.0, 8991.0, 9009.0),       # limits not given: ±3σ
    "backlash": RandomSpec("backlash", 1.0, 0.002, 0.994, 1.006),     # limits not given: ±3σ
}


#: truncation half-widths of the centred speed [r/min] and power [W] cases of :func:`centred_case` (±3σ, ±10 kW)
CENTRED_LIMITS = {"speed": 9.0, "power": 1e4}


def centred_case(name: str, speed_rpm: float, power: float) -> RandomSpec:
    """Seed case ``name`` of :data:`SEED_CASES`, its speed and power cases centred on the operating point.

    Parameters
    ----------
    name : key of :data:`SEED_CASES`
    speed_rpm : mean of the speed case (σ = 3 r/min, limits ±9 r/min) [r/min]
    power : mean of the power case (σ = 3 kW, limits ±10 kW as in the seed) [W]
    """
    check_choice("random case", name, tuple(SEED_CASES))
    if name == "speed":
        d = CENTRED_LIMITS["speed"]
        return RandomSpec("speed", speed_rpm, 3.0, speed_rpm - d, speed_rpm + d)
    if name == "power":
        d = CENTRED_LIMITS["power"]
        return RandomSpec("power", power, 3e3, power - d, power + d)
    return SEED_CASES[name]


def draw(spec: RandomSpec, rng: np.random.Generator, size: int) -> np.ndarray:
    """``size`` draws of the truncated normal of ``spec`` with generator ``rng`` (parameter unit)."""
    lo, hi = spec.limits
    if spec.std == 0.0:
        return np.full(size, spec.mean)
    if spec.method == "scipy":
        from scipy.stats import truncnorm
        a, b = (lo - spec.mean) / spec.std, (hi - spec.mean) / spec.std
        return truncnorm.rvs(a, b, loc=spec.mean, scale=spec.std, size=size, random_state=rng)
    out = np.empty(size)
    todo = np.arange(size)
    for _ in range(1000):
        if spec.method == "normal":
            xi = rng.standard_normal(todo.size)
        else:
            xi = rng.random((todo.size, 12)).sum(axis=1) - 6.0
        v = spec.mean + spec.std * xi
        ok = (v >= lo) & (v <= hi)
        out[todo[ok]] = v[ok]
        todo = todo[~ok]
        if todo.size == 0:
            return out
    raise ValueError(f"lo/hi = {(lo, hi)} is invalid: acceptance too small for mean {spec.mean}, std {spec.std}")


def draw_cells(spec: RandomSpec, idx, n_periods: int) -> np.ndarray:
    """Draws of shape (len(idx), n_periods): one per mesh cycle, cell ``c`` seeded by ``[spec.seed, c]``."""
    idx = np.asarray(idx, dtype=np.int64)
    out = np.empty((idx.size, n_periods))
    for r, c in enumerate(idx):
        out[r] = draw(spec, np.random.default_rng([spec.seed, int(c)]), n_periods)
    return out
