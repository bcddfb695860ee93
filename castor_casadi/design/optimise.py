"""The thesis API's optimiser: `optimise(params, ...)` -> `OptimisationResult`, a binding of the one design
optimiser (`castor_casadi.design.builder.design`) with the straight-line objectives' defaults
(objective="free_moment": the castor's phi_x, phi_y, sigma and one b_P free, both floors in a straight
line, 6 starts; "shortest_bar": the thesis's Section VII-C question). ``params`` is the thesis's
`Parameters` (or any chair the builder takes). docs/optimiser.md describes the problem; the result's
fields are `castor_casadi.design.result.OptimisationResult`'s.
"""
from __future__ import annotations

from .blocks.geometry import ANGLE_NAMES, DEFAULT_BOUNDS
from .blocks.push import PUSH_MODES
from .blocks.sector import SECTOR_METHODS, SECTOR_TOL
from .blocks.steady_states import DELTA_MAX
from .result import OptimisationFailed, OptimisationResult, ScenarioResult
from .scenarios import Scenario
from .statics import normal_trail, static_profile, swivel_grid
from .verify import CONSTRAINT_TOL, SUCCESS_STATUSES, VERIFY_ATOL, VERIFY_OUTPUTS, VERIFY_RTOL, StartOutcome

__all__ = ["optimise", "OptimisationResult", "OptimisationFailed", "Scenario", "ScenarioResult", "StartOutcome",
           "normal_trail", "static_profile", "swivel_grid", "CONSTRAINT_TOL", "SUCCESS_STATUSES", "VERIFY_ATOL",
           "VERIFY_OUTPUTS", "VERIFY_RTOL", "DELTA_MAX", "SECTOR_TOL", "ANGLE_NAMES", "DEFAULT_BOUNDS", "PUSH_MODES",
           "SECTOR_METHODS", "DEFAULT_FREE", "MIN_TRAIL"]

DEFAULT_FREE = ("phi_x", "phi_y", "sigma", "b_P")
#: Default least normal trail T_n (m): the moment arm of F_t about the swivel axis at the steady state.
MIN_TRAIL = 1e-3


def optimise(params=None, *, free=DEFAULT_FREE, surfaces=("hard", "carpet"), curvatures=(0.0,), scenarios=None,
             objective: str = "free_moment", push: str = "shared", bar_length: float | None = None,
             bounds: dict | None = None, regularisation: float | None = None, max_F_t: float | None = None,
             max_F_P: float | None = None, preferred_sector: tuple | None = None, sector_method: str = "slope",
             max_dz_D: float | None = None, n_swivel: int = 36, starts=6, seed: int = 6,
             swivel: str = "multibody", min_trail: float = MIN_TRAIL) -> OptimisationResult:
    """Optimise the design ``params`` (default: Table II on a hard floor) for the scenarios: the product of
    ``surfaces`` and ``curvatures`` (kappa = 1/r_turn, 1/m) or ``scenarios``. The options are those of the
    registry (design/registry.py; None: the objective's default or off). The result is a success only
    when verified (IPOPT success, constraint violation <= CONSTRAINT_TOL, every scenario re-solved by
    steady.solve on the trailing branch and agreeing to VERIFY_ATOL + VERIFY_RTOL |value|)."""
    from .builder import design
    options = dict(free=free, surfaces=surfaces, curvatures=curvatures, scenarios=scenarios, push=push,
                   bar_length=bar_length, bounds=bounds, regularisation=regularisation, max_F_t=max_F_t,
                   max_F_P=max_F_P, preferred_sector=preferred_sector, sector_method=sector_method,
                   max_dz_D=max_dz_D, n_swivel=n_swivel, starts=starts, seed=seed, swivel=swivel,
                   min_trail=min_trail)
    return design(params, objective=objective, **{k: v for k, v in options.items() if v is not None}).result
