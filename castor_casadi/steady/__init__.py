"""The exact steady state (uniform circular motion) of any chair: the one steady-state solver.

Any number of castors, fixed wheels on one rigid axle, loads by shares or by springs; the thesis chair is
a chair like any other, and the thesis API (`castor_casadi.steady.thesis`: `Parameters`, the legacy p,
generated/) is a binding onto this solver.

- `solve(chair, kappa, v_wc, branch, ...)` -> `ChairSteadyState` (one point), `sweep(chair, ...)` -> arrays;
  ``chair``: a built-in name, a chair file, a `castor_casadi.chair.Chair` or thesis `Parameters`
  (`target`); options ``swivel`` ("multibody" or the thesis's "eq23", per castor), ``terms`` (the Fig. 9
  split of F_P and M'_-P), ``small_angle`` (the thesis's small-angle formulas beside the exact state);
- equations.py: the equations on the chair Model interface (docs/chairs.md), per-castor stability, the
  options; terms.py: the term split; flags.py: the plausibility flags (kernel outputs); compare.py: the
  small-angle comparison;
- kernels.py: the compiled point and chunk kernels; target.py: what a chair is solved as;
- solve.py / sweep.py: branch choice per castor and verification; results.py: result objects, warnings;
- table.py: the rows of `castor-casadi steady` (JSON, CSV, the printed table); timing.py: bench figures.
"""
from .equations import SWIVEL_MODELS, Options
from .results import CastorState, ChairSteadyState
from .solve import BRANCHES, RESIDUAL_TOL, NoStableBranchError, SteadyStateError, solve
from .sweep import SweepResult, sweep
from .target import Target, target

__all__ = ["BRANCHES", "RESIDUAL_TOL", "SWIVEL_MODELS", "CastorState", "ChairSteadyState", "NoStableBranchError",
           "Options", "SteadyStateError", "SweepResult", "Target", "solve", "sweep", "target"]
