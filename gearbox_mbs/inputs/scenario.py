"""Operating scenario: speed, load ramp, deviations, duration (the solver settings are in :mod:`gearbox_mbs.inputs.solver`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

from gearbox_mbs.errors import ParameterError, check_choice, check_int, check_real
from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.inputs.solver import SolverSettings

RAMP_SHAPES = ("cosine", "linear")


def ramp(t: float, duration: float, shape: str = "cosine") -> float:
    """Ramp factor 0 → 1 over ``duration`` [s] at time ``t`` [s] ('cosine': C¹ smooth; 'linear')."""
    if duration <= 0 or t >= duration:
        return 1.0
    if t <= 0:
        return 0.0
    x = t / duration
    return x if shape == "linear" else 0.5 * (1.0 - math.cos(math.pi * x))


def ramp_integral(t: float, duration: float, shape: str = "cosine") -> float:
    """∫₀ᵗ ramp(τ) dτ [s]."""
    if duration <= 0:
        return max(t, 0.0)
    if t <= 0:
        return 0.0
    if t >= duration:
        return 0.5 * duration + (t - duration)          # both shapes integrate to T/2 over the ramp
    if shape == "linear":
        return 0.5 * t * t / duration
    return 0.5 * t - 0.5 * duration / math.pi * math.sin(math.pi * t / duration)


@dataclass(frozen=True)
class Scenario:
    """One operating case.

    Parameters
    ----------
    name : label
    speed_rpm : speed of the drive (input) shaft [1/min] (> 0: counter-clockwise about +z)
    speed_ramp_s : ramp-up time of the speed reference [s]; 0 = start at full speed
    torque : output (load) torque [N·m]; > 0 resists the output rotation (the drive shaft drives, contact on
        the drive flanks); < 0 = overrun / coast: the output shaft pushes in its sense of rotation, the drive's
        speed controller brakes, and the meshes run on their back flanks (mesh_force < 0, contact_fraction 0);
        coast needs friction = 0 on every mesh (friction is modelled on the drive flank only)
    torque_ramp_s : ramp time of the load torque [s] (seed 002: 0.2 s)
    ramp_shape : 'cosine' (C¹) or 'linear'
    t_end : simulated time [s]
    steady_start : start of the steady-state window [s]; ``None`` = end of the ramps + 0.1 s
    deviations : mapping mesh name → tuple of :class:`gearbox_mbs.geometry.deviations.HalfDeviation`
        (which gear, which half, what error); empty = perfect gears
    solver : :class:`SolverSettings`
    seed : random seed recorded in the metadata (for scenarios that draw deviations) [-]
    """

    name: str = "baseline"
    speed_rpm: float = 600.0
    speed_ramp_s: float = 0.0
    torque: float = 560e3
    torque_ramp_s: float = 0.2
    ramp_shape: str = "cosine"
    t_end: float = 1.5
    steady_start: float | None = None
    deviations: Mapping[str, Any] = field(default_factory=dict)
    solver: SolverSettings = field(default_factory=SolverSettings)
    seed: int = 0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError("name", self.name, "must be a non-empty string")
        check_real("speed_rpm", self.speed_rpm, 0.0, 1e5, lo_open=True, unit="1/min")
        check_real("speed_ramp_s", self.speed_ramp_s, 0.0, 1e3, unit="s")
        check_real("torque", self.torque, -1e9, 1e9, unit="N·m")
        check_real("torque_ramp_s", self.torque_ramp_s, 0.0, 1e3, unit="s")
        check_choice("ramp_shape", self.ramp_shape, RAMP_SHAPES)
        check_real("t_end", self.t_end, 0.0, 1e4, lo_open=True, unit="s")
        if self.steady_start is not None:
            check_real("steady_start", self.steady_start, 0.0, self.t_end, hi_open=True, unit="s")
        if not isinstance(self.solver, SolverSettings):
            raise ParameterError("solver", type(self.solver).__name__, "must be a SolverSettings")

        if not isinstance(self.deviations, Mapping):
            raise ParameterError("deviations", self.deviations,
                                 "must be a mapping mesh name → HalfDeviation or tuple of HalfDeviation")
        devs = {}
        for k, v in self.deviations.items():
            valid = "keys are mesh names (str), values a HalfDeviation or a tuple of HalfDeviation"
            if isinstance(v, HalfDeviation):
                v = (v,)
            elif isinstance(v, (str, bytes, Mapping)):
                raise ParameterError(f"deviations[{k!r}]", v, valid)
            else:
                try:
                    v = tuple(v)            # materialise once (a generator must not be consumed by the check)
                except TypeError:
                    raise ParameterError(f"deviations[{k!r}]", v, valid) from None
            if not isinstance(k, str) or not all(isinstance(d, HalfDeviation) for d in v):
                raise ParameterError(f"deviations[{k!r}]", v, valid)
            devs[k] = v
        object.__setattr__(self, "deviations", devs)
        check_int("seed", self.seed, 0, 2**63 - 1)

    @property
    def omega(self) -> float:
        """Final drive speed [rad/s]."""
        return self.speed_rpm * 2 * math.pi / 60.0

    @property
    def steady_window_start(self) -> float:
        """Start of the steady-state window [s]."""
        if self.steady_start is not None:
            return self.steady_start
        return min(max(self.speed_ramp_s, self.torque_ramp_s) + 0.1, 0.5 * self.t_end)

    def drive_reference(self, t: float) -> tuple[float, float]:
        """Reference angle [rad] and speed [rad/s] of the drive shaft at ``t`` [s]."""
        om = self.omega
        return (om * ramp_integral(t, self.speed_ramp_s, self.ramp_shape),
                om * ramp(t, self.speed_ramp_s, self.ramp_shape))

    def load_torque(self, t: float) -> float:
        """Signed load torque at ``t`` [N·m] (> 0 resists the output rotation, < 0 coast)."""
        return self.torque * ramp(t, self.torque_ramp_s, self.ramp_shape)

    def with_(self, **changes) -> "Scenario":
        return replace(self, **changes)

    def describe(self) -> dict:
        """JSON-able summary (deviation factories by their repr)."""
        return dict(name=self.name, speed_rpm=self.speed_rpm, speed_ramp_s=self.speed_ramp_s, torque=self.torque,
                    torque_ramp_s=self.torque_ramp_s, ramp_shape=self.ramp_shape, t_end=self.t_end,
                    steady_start=self.steady_window_start,
                    deviations={k: [d.__dict__.copy() for d in v] for k, v in dict(self.deviations).items()},
                    solver=self.solver.__dict__.copy(), seed=self.seed)
