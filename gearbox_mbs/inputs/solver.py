"""Time-integration settings of a run (method, step, Newton iteration, threads)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from gearbox_mbs.errors import check_bool, check_choice, check_int, check_real

METHODS = ("generalized-alpha", "newmark")
ROTATION_NODES = ("lie-group", "euler-parameters")      # the first is the default


@dataclass(frozen=True)
class SolverSettings:
    """Time integration settings.

    Parameters
    ----------
    method : 'generalized-alpha' (default) or 'newmark' (β = 1/4, γ = 1/2, no numerical damping)
    spectral_radius : ρ∞ of generalized-α [-]
    steps_per_mesh : time steps per mesh period at the final speed [-] (warning below 40)
    dt : explicit time step [s] (overrides ``steps_per_mesh``); a warning is issued if it gives fewer
        than 40 steps per mesh period
    newton_rtol : relative Newton tolerance [-]; newton_max_iter : iterations [-]
    modified_newton : reuse the Jacobian between iterations/steps
    jacobian_every_step : with modified Newton, recompute the Jacobian once at every step
    newton_contractivity : with modified Newton, recompute the Jacobian when an iteration reduces the residual
        by less than this factor [-] (Exudyn's ``modifiedNewtonContractivity``, its default 0.5). 0.1: the
        nonlinear formulation of the seed gearbox takes 2.7 iterations per step on Lie-group nodes (4.5 on
        Euler-parameter nodes, 7.1 there with 0.5; validation/perf/newton_updates.py); the linear formulation
        keeps its one Jacobian either way
    adaptive_step : let Exudyn halve the step on Newton failure (and recover)
    threads : Exudyn threads [-]
    compiled : evaluate the mesh elements with the numba kernel (≈ 4–6× faster than numpy; the first use on
        a machine compiles it, ≈ 15 s CPU, then it is cached)
    rotation_nodes : the nonlinear formulation's shaft-node rotation coordinates: 'lie-group' (Exudyn's
        ``NodeRigidBodyRotVecLG``, updated on the rotation group) or 'euler-parameters' (``NodeRigidBodyEP``);
        the linear formulation has none
    """

    method: str = "generalized-alpha"
    spectral_radius: float = 0.8
    steps_per_mesh: int = 40
    dt: float | None = None
    newton_rtol: float = 1e-6
    newton_max_iter: int = 12
    modified_newton: bool = True
    jacobian_every_step: bool = False
    newton_contractivity: float = 0.1
    adaptive_step: bool = True
    threads: int = 1
    compiled: bool = True
    rotation_nodes: str = ROTATION_NODES[0]

    def __post_init__(self):
        check_choice("method", self.method, METHODS)
        check_choice("rotation_nodes", self.rotation_nodes, ROTATION_NODES)
        check_real("spectral_radius", self.spectral_radius, 0.0, 1.0)
        check_int("steps_per_mesh", self.steps_per_mesh, 2, 10000)
        if self.dt is not None:
            check_real("dt", self.dt, 0.0, 1.0, lo_open=True, unit="s")
        check_real("newton_rtol", self.newton_rtol, 0.0, 1.0, lo_open=True)
        check_int("newton_max_iter", self.newton_max_iter, 1, 1000)
        check_real("newton_contractivity", self.newton_contractivity, 0.0, 1.0, lo_open=True, hi_open=True)
        check_int("threads", self.threads, 1, 64)
        for name in ("modified_newton", "jacobian_every_step", "adaptive_step", "compiled"):
            object.__setattr__(self, name, check_bool(name, getattr(self, name)))

    def with_(self, **changes) -> "SolverSettings":
        return replace(self, **changes)
