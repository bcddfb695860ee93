"""The designer's main job, `design(chair)` with the default objective turning_effort: the names the
callers of the main job use (the library's one optimiser is design/builder.py, the main job's objective
design/objectives/turning_effort.py; docs/optimiser.md)."""
from __future__ import annotations

from .builder import DesignResult, design
from .objectives.turning_effort import AUXILIARY, OBJECTIVE_TEXT, REFERENCES, ROBUST_MODES, reference_chair
from .registry import IPOPT_MAIN as IPOPT_OPTIONS

#: The thesis chair's decision variables of the main job (all the buildable geometry and one b_P)
DESIGN_NAMES = ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")
DESIGN_FREE = DESIGN_NAMES + ("b_P",)

#: the options that give today's main job (issue 18's default) whatever the default becomes: no hands-off
#: constraint, the fixed bounds' table, the caregiver 0.07 m beside the wheel's hub (docs/optimiser.md names
#: them on its command line; tests/test_design.py checks both)
TODAY = {"stable_from": "off", "bound_rules": "fixed", "tyre_width": 0.0}

__all__ = ["TODAY", "design", "DesignResult", "reference_chair", "DESIGN_NAMES", "DESIGN_FREE", "IPOPT_OPTIONS",
           "AUXILIARY",
           "OBJECTIVE_TEXT", "REFERENCES", "ROBUST_MODES"]
