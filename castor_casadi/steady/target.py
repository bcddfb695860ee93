"""What a steady state is solved for: `target` turns a chair given as a built-in name, a chair file, a
`castor_casadi.chair.Chair` or the thesis's `Parameters` into a `Target` (the routing of every steady
command and study lives here, not in the commands).

- a `Chair` (and a name or file, through `castor_casadi.chair.load_chair`): its chair model
  (`model.chair_model(chair.structure)`) on the chair's p (``structure.p_layout()``), the thesis chair
  like any other;
- a Chair whose castors slip or give (a finite C_alpha or k_lat, issue 20): the Target of its rigid castors
  (``chair.without_compliances()``, whose kernels give each point's start) marked ``compliant``, its source
  the chair itself; `solve` and `sweep` then refine every point with the compliances (`compliant`);
- thesis `Parameters`: the thesis binding, the thesis model (`model.model()`) on the legacy 32-entry p
  (`parameters.P_LAYOUT`) that generated/ and the thesis API (`castor_casadi.steady.thesis`) use.

A Target knows its p, names, p layout and output layouts without building the symbolic model: a steady
point in a new process loads its compiled kernel by model version (`kernels`).

On an inclined floor (castor_casadi.mechanics.floor: a chair's grade and cross_slope, entries of its p)
the straight run (kappa = 0) at constant speed is a steady state in any heading; a turn is not
(`check_floor` refuses it, naming why).
"""
from __future__ import annotations

import functools
import os
import weakref
from dataclasses import dataclass

import numpy as np

from ..mechanics.floor import FLOOR_KEYS
from ..parameters import P_LAYOUT, ParameterError, Parameters
from . import kernels
from .equations import Options, options
from .roles import Roles


@dataclass(frozen=True, eq=False)
class Target:
    """A chair to solve: ``key`` ("thesis" for the thesis binding, else the chair's structure) is what the
    model and its kernels depend on; ``p`` the parameter vector; ``source`` the Parameters or Chair."""
    key: object
    p: np.ndarray
    name: str
    source: object
    roles: Roles
    load_mode: str = "shares"
    #: the source chair's castors slip or give: the kernels solve its rigid castors, `compliant` refines
    compliant: bool = False

    @property
    def model(self):
        """The symbolic model (built on first use)."""
        from ..model import chair_model, model
        return model("constraint", "exact", "tmt") if self.key == "thesis" else chair_model(self.key)

    @property
    def castors(self) -> tuple:
        return self.roles.castors

    @property
    def wheels(self) -> tuple:
        return self.roles.wheels

    @property
    def kappa(self) -> float:
        """The target's own curvature (1/r_turn of its design), 1/m."""
        return float(self.p[self.roles.layout.index("kappa")])

    @property
    def thesis(self) -> bool:
        """The thesis binding (legacy p)."""
        return self.key == "thesis"

    @property
    def inclined(self) -> bool:
        """The model of an inclined floor (grade and cross_slope are entries of p)."""
        return FLOOR_KEYS[0] in self.roles.layout

    @property
    def of(self) -> str:
        """" of NAME" for messages about a chair; "" for the thesis binding, whose messages are the thesis
        API's (they name the design instead)."""
        return "" if self.thesis else f" of {self.name}"

    @functools.cached_property
    def design(self) -> str:
        """The design in a message: the parameters that differ from Table II, or the chair's name."""
        if self.thesis:
            from .checks import design_changes
            return design_changes(self.source)
        return f"chair {self.name}"

    @functools.cached_property
    def positions(self) -> dict:
        """Fixed wheel -> (a, b) in B (floats)."""
        R = self.roles
        return {w: (float(R.wheel(self.p, w, "a")), float(R.wheel(self.p, w, "b"))) for w in R.wheels}

    def layout(self, opts: Options):
        """The output layout of this target's kernels with ``opts``."""
        return kernels.out_layout(self.castors, self.wheels, self.load_mode, opts.terms)

    def options(self, swivel="multibody", terms: bool = False) -> Options:
        """`equations.options` for this target's castors (its messages name the chair). The thesis
        binding iterates Newton on all three kinematic unknowns ("full"), the iteration whose round-off
        the thesis's stored numbers carry; every chair on the swivel angles alone ("reduced")."""
        if terms and self.load_mode != "shares":
            from .terms import SPRINGS_REFUSAL
            raise ValueError(f"chair {self.name}: {SPRINGS_REFUSAL}")
        if terms and self.inclined:
            from .terms import SLOPE_REFUSAL
            raise ValueError(f"chair {self.name}: {SLOPE_REFUSAL}")
        opts = options(self.castors, swivel, terms, where=f"steady state of {self.name}",
                       newton="full" if self.thesis else "reduced")
        if self.compliant:
            from .compliant import check_options
            check_options(self.name, self.load_mode, opts.swivel, terms)
        return opts


_THESIS_ROLES = None
_BY_ID: dict = {}


def _thesis_roles() -> Roles:
    global _THESIS_ROLES
    if _THESIS_ROLES is None:
        _THESIS_ROLES = Roles(P_LAYOUT, ("f1",))
    return _THESIS_ROLES


@functools.lru_cache(maxsize=None)
def _chair_roles(structure) -> Roles:
    return Roles(structure.p_layout(), structure.castors, structure.wheels)


def _remembered(obj, make, inclined: bool = False):
    """The Target of an (immutable) Parameters or Chair, made once per object while it lives."""
    key = (id(obj), inclined)
    hit = _BY_ID.get(key)
    if hit is not None and hit[0]() is obj:
        return hit[1]
    t = make(obj, inclined)
    _BY_ID[key] = (weakref.ref(obj, lambda _, k=key, by_id=_BY_ID: by_id.pop(k, None)), t)
    return t


def _of_parameters(params: Parameters, inclined: bool = False) -> Target:
    return Target("thesis", params.to_vector(), "thesis", params, _thesis_roles())


def _of_chair(chair, inclined: bool = False) -> Target:
    rigid = chair.without_compliances()          # the chair itself where no castor slips or gives
    on = True if inclined else None              # a level chair on the inclined floor's model: p has grade 0
    s = rigid.structure_on(on)
    return Target(s, np.asarray(rigid.to_vector(on), float), chair.name, chair, _chair_roles(s), s.load_mode,
                  rigid is not chair)


def target(chair, inclined: bool = False) -> Target:
    """The Target of ``chair``: a built-in chair's name or a chair file (str or path), a Chair, thesis
    Parameters, or a Target (returned as it is). ``inclined``: the inclined floor's model even where the
    chair's floor is level (grade and cross_slope entries of p at the chair's values, 0: for a sweep over
    them through the level floor; thesis Parameters then as their chair)."""
    if isinstance(chair, Target):
        return chair
    if isinstance(chair, Parameters) and inclined:
        from ..chair import Chair
        chair = Chair.from_parameters(chair)
    if isinstance(chair, Parameters):
        return _remembered(chair, _of_parameters)
    if isinstance(chair, (str, os.PathLike)):
        from ..chair import as_design
        chair = as_design(chair)
    if getattr(chair, "structure", None) is None:
        raise TypeError(f"steady state: expected a chair (a built-in name, a chair file, a Chair) or thesis "
                        f"Parameters, got {type(chair).__name__}")
    return _remembered(chair, _of_chair, inclined)


#: why a turn on an inclined floor is refused (the end of the one-line message)
TURN_ON_SLOPE = ("a steady turn on a slope is not a steady state: as the chair turns, the weight's pull along "
                 "the floor turns relative to it, so the castors' forces, the push and the free moment change "
                 "around the circle; allowed on an inclined floor: kappa = 0 (the straight run at constant speed, "
                 "a steady state in any heading: give grade and cross_slope along and across it), or simulate "
                 "the turn")


def check_floor(t: Target, kappa, grade=None, cross_slope=None) -> None:
    """Refuse a turn (kappa != 0) on an inclined floor, naming the first such point; ``kappa``, ``grade``,
    ``cross_slope``: scalars or one value per point (grade, cross_slope default: the target's)."""
    if not t.inclined:
        return
    layout = t.roles.layout
    floor = [t.p[layout.index(k)] if v is None else v for k, v in zip(FLOOR_KEYS, (grade, cross_slope))]
    kappa, g, c = np.broadcast_arrays(*(np.asarray(x, float) for x in (kappa, *floor)))
    bad = np.flatnonzero((kappa.ravel() != 0) & ((g.ravel() != 0) | (c.ravel() != 0)))
    if bad.size:
        i = bad[0]
        at = f" (point {i} of {kappa.size})" if kappa.size > 1 else ""
        raise ParameterError(f"kappa = {float(kappa.ravel()[i])!r} 1/m on an inclined floor (grade = "
                             f"{float(g.ravel()[i])!r} rad, cross_slope = {float(c.ravel()[i])!r} rad){at}: "
                             + TURN_ON_SLOPE)
