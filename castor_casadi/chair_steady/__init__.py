"""The former name of `castor_casadi.steady`, the one steady-state solver, kept importable while
castor_casadi.design imports ``chair_steady``, ``chair_steady.kernels`` and ``chair_steady.equations``:
those names are the very modules of `castor_casadi.steady` (nothing is implemented here). New code
imports castor_casadi.steady."""
import importlib
import sys

from ..steady import *  # noqa: F401,F403 (the same names)
from ..steady import solve, sweep  # noqa: F401 (the functions, as before)

for _name in ("compare", "equations", "kernels", "results", "roles", "solve", "sweep", "target", "terms",
              "timing"):
    sys.modules[f"{__name__}.{_name}"] = importlib.import_module(f"castor_casadi.steady.{_name}")
equations = sys.modules[f"{__name__}.equations"]
kernels = sys.modules[f"{__name__}.kernels"]
results = sys.modules[f"{__name__}.results"]
roles = sys.modules[f"{__name__}.roles"]
