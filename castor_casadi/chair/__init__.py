"""Chairs as data (issue 10): a body, castors and fixed wheels with their supports, floor and use.

Pure data (no CasADi): the components (`Share`, `Spring`, `Rigid`, `Castor`, `FixedWheel`, `Body`,
`Environment`, `Use`), the validated `Chair`, its hashable `ChairStructure` (what a model depends on) and
parameter layout p, the built-in chairs and chair files (TOML). docs/chairs.md describes all of it.
"""
from .builtins import BUILTINS, builtin
from .chair import LOAD_MODES, TOLERANCE, Chair, ChairStructure
from .components import Body, Castor, ChairError, Environment, FixedWheel, Rigid, Share, Spring, Use
from .files import as_chair, as_design, load_chair

__all__ = ["BUILTINS", "LOAD_MODES", "TOLERANCE", "Body", "Castor", "Chair", "ChairError", "ChairStructure",
           "Environment", "FixedWheel", "Rigid", "Share", "Spring", "Use", "as_chair", "as_design", "builtin",
           "load_chair"]
