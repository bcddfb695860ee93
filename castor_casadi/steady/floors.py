"""Chairs on the floors they meet: straight runs on cross-slopes and ramps (issue 21; docs/slopes.md).

The floors (`Floor`): a grade (along the path, positive uphill) and a cross-slope (positive: the floor
falls to the chair's right), in rad, as castor_casadi.mechanics.floor defines them. `FLOORS` are the
accessibility rules' limits: a pavement's 2 % drainage cross-slope either way and a 1:12 ramp up.

- `straight_runs(chair, floors)`: the straight run at the chair's speed on each floor (one steady-state
  sweep on the inclined floor's model), with the push force, the free moment at the chair's push point and
  the zero-moment push position b_P = M'_-P / F_P (Eq. 22) there: what the design report compares for a
  design and its reference chair;
- `load_note(chair, floor)`: why a shares-mode chair's loads do not follow the slope (empty for a springs
  chair or a level floor), and `springs_counterpart(chair, h_G)`: the chair in springs mode, whose loads do;
- closed forms of the shares model with massless castors (docs/slopes.md, "Closed forms"), exact in the
  model whatever the castors' geometry: `shares_push_force`, `shares_free_moment` and the cross-slope
  moment's slope `cross_slope_moment_rate` (the downhill turning moment per radian).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

#: a 2 % cross-slope (rad), the usual accessibility limit for drainage
CROSS_SLOPE_2PC = math.atan(0.02)
#: a 1:12 ramp (rad), the steepest ramp of the accessibility rules
RAMP_1_12 = math.atan(1 / 12)


@dataclass(frozen=True)
class Floor:
    """A plane floor: ``grade`` and ``cross_slope`` in rad (0, 0: level) and a label for reports."""
    name: str
    grade: float = 0.0
    cross_slope: float = 0.0

    def as_json(self) -> dict:
        return {"floor": self.name, "grade": self.grade, "cross_slope": self.cross_slope}

    @classmethod
    def of_plane(cls, name: str, slope: float, heading: float) -> "Floor":
        """A plane of steepest slope ``slope`` (rad) whose fall line lies at ``heading`` (rad) to the right
        of the direction of travel (0: the path runs straight down it, pi/2: across it, falling right):
        sin(grade) = -sin(slope) cos(heading), sin(cross_slope) = sin(slope) sin(heading)."""
        s = math.sin(slope)
        return cls(name, math.asin(-s * math.cos(heading)), math.asin(s * math.sin(heading)))


LEVEL = Floor("level")
#: the default floors of a design's report: the straight line on +-2 % cross-slope and up a 1:12 ramp
FLOORS = (Floor("cross-slope 2 % falling right", 0.0, CROSS_SLOPE_2PC),
          Floor("cross-slope 2 % falling left", 0.0, -CROSS_SLOPE_2PC),
          Floor("ramp 1:12 up", RAMP_1_12, 0.0))


@dataclass(frozen=True)
class FloorRun:
    """The straight run of a chair on one floor: push force F_P (N), free moment M'_P about B (Eq. 20)
    and M_P at the chair's push point b_P (N m), the zero-moment push position ``b_P_zero`` (m, Eq. 22;
    None where F_P = 0), the steady state (steady.ChairSteadyState) and the load note."""
    floor: Floor
    F_P: float
    M_prime_P: float
    M_P: float
    b_P: float
    b_P_zero: float | None
    state: object
    note: str = ""

    def as_json(self) -> dict:
        return self.floor.as_json() | {"F_P": self.F_P, "M_prime_P": self.M_prime_P, "M_P": self.M_P,
                                       "b_P": self.b_P, "b_P_zero": self.b_P_zero, "note": self.note}


def _chair(chair):
    """A Chair for a Chair or thesis-shaped Parameters."""
    from ..chair import Chair
    from ..parameters import Parameters
    return Chair.from_parameters(chair) if isinstance(chair, Parameters) else chair


def on_floor(chair, floor: Floor):
    """The chair (a Chair, or thesis-shaped Parameters) on ``floor``."""
    return _chair(chair).with_(grade=floor.grade, cross_slope=floor.cross_slope)


def straight_runs(chair, floors=(LEVEL, *FLOORS), branch: str = "stable") -> list[FloorRun]:
    """The straight run (kappa = 0, the chair's v_wc) of ``chair`` on each floor of ``floors``, solved as one
    sweep of the inclined floor's model (castor_casadi.steady; SteadyStateError or
    NoStableBranchError where a point is not verified)."""
    from .. import steady
    base = _chair(chair)
    floors = tuple(floors)
    out = steady.sweep(base, kappa=0.0, branch=branch,
                       vary={"grade": np.array([f.grade for f in floors], float),
                             "cross_slope": np.array([f.cross_slope for f in floors], float)})
    b_P = base.body.b_P
    runs = []
    for i, f in enumerate(floors):
        F_P, M_prime = float(out["F_P"][i]), float(out["M_prime_P"][i])
        runs.append(FloorRun(f, F_P, M_prime, float(out["M_P"][i]), b_P, -M_prime / F_P if F_P != 0 else None,
                             out.state(i), load_note(base, f)))
    return runs


def load_note(chair, floor: Floor) -> str:
    """'' for a springs-mode chair or a level floor; else the consequence of the shares mode on the slope."""
    chair = _chair(chair)
    if chair.load_mode == "springs" or (floor.grade == 0 and floor.cross_slope == 0):
        return ""
    return (f"chair {chair.name} is in shares mode: its loads are its shares of the weight's normal component "
            "and do not transfer on the slope (no height of G: the thesis's planar model), so a ramp does not "
            "unload its castors nor a cross-slope its uphill wheels; springs_counterpart(chair, h_G) (load mode "
            "springs, G at its height) has the loads of the slope")


def springs_counterpart(chair, h_G: float, k: float = 1.0e5, c: float = 500.0, name: str | None = None):
    """The chair in load mode "springs": G where the shares put it (Eq. 8 generalised) at height ``h_G``
    (m), every castor and fixed wheel on a spring ``k`` (N/m) with damper ``c`` (N s/m), preloaded with its
    rest load on a level floor so that the chair stands level there (its reference pose). Its loads follow
    from its equilibrium at the wheels' contacts (docs/chairs.md, "Load distribution"), on a slope with the
    load transfer of G's height; on the level a castor carries W a_G / a_C of a three-wheeler (its
    contact's a_C lies L_ex behind its mount, where the shares put its load), so compare a design on a slope
    with the counterpart's own level run. A springs chair is returned as it is."""
    from ..chair import Castor, Chair, Spring
    chair = _chair(chair)
    if chair.load_mode != "shares":
        return chair
    body = replace(chair.body, a_G=chair.a_G, b_G=chair.b_G, h_G=h_G)

    def build(dz):
        return Chair(name or f"{chair.name}_springs", body,
                     tuple(replace(x, support=Spring(k=k, c=c, dz=dz.get(x.name, 0.0))) for x in chair.castors),
                     tuple(replace(w, support=Spring(k=k, c=c, dz=dz.get(w.name, 0.0))) for w in chair.wheels),
                     "springs", replace(chair.environment, grade=0.0, cross_slope=0.0), chair.use)
    rest = build({}).rest_loads()
    own = {x.name: (x.m_f + x.m_w) * chair.environment.g if isinstance(x, Castor) else 0.0 for x in chair.components}
    level = build({n: (rest[n] - own[n]) / k for n in rest})
    return level.with_(grade=chair.environment.grade, cross_slope=chair.environment.cross_slope)


# --- closed forms of the shares model with massless castors (docs/slopes.md) -------------------------------
def _direction(grade: float, cross_slope: float) -> tuple:
    s_g, s_c = math.sin(grade), math.sin(cross_slope)
    return -s_g, s_c, math.sqrt(1.0 - s_g ** 2 - s_c ** 2)


def _massless_shares(chair) -> None:
    if chair.load_mode != "shares" or any(c.m_f or c.m_w for c in chair.castors):
        raise ValueError(f"chair {chair.name}: the closed forms are those of a shares-mode chair with massless "
                         "castors (the thesis's model)")


def shares_push_force(chair, F_P_level: float, grade: float, cross_slope: float = 0.0) -> float:
    """F_P on the floor: u_3 F_P(level) + W sin(grade) (W = m_wc g, u the floor's gravity direction): the
    loads, and with them every rolling resistance and castor force, scale with the weight's normal
    component u_3 W, and the push also carries the weight's downhill component along the path."""
    chair = _chair(chair)
    _massless_shares(chair)
    u = _direction(grade, cross_slope)
    return u[2] * F_P_level - chair.body.m_wc * chair.environment.g * u[0]


def shares_free_moment(chair, M_prime_P_level: float, grade: float, cross_slope: float = 0.0) -> float:
    """M'_P on the floor: u_3 M'_P(level) - W ((a_G - a_axle) sin(cross_slope) + b_G sin(grade)): the
    caregiver holds the moment about B of the weight's component along the floor at G and of the fixed
    wheels' axle (at a_axle, 0 for the thesis's chair) that takes its lateral part."""
    chair = _chair(chair)
    _massless_shares(chair)
    u = _direction(grade, cross_slope)
    W = chair.body.m_wc * chair.environment.g
    return u[2] * M_prime_P_level - W * ((chair.a_G - chair.wheels[0].a) * u[1] - chair.b_G * u[0])


def cross_slope_moment_rate(chair) -> float:
    """dM_P / d(cross_slope) at a level floor, N m/rad: -W (a_G - a_axle) (the lateral pull of the weight
    at G, a_G - a_axle ahead of the fixed wheels' axle, which holds the chair sideways; the normal loads
    change only at second order). The downhill turning moment that the caregiver holds rises by
    W (a_G - a_axle) per radian, pi/180 of that per degree."""
    chair = _chair(chair)
    _massless_shares(chair)
    return -chair.body.m_wc * chair.environment.g * (chair.a_G - chair.wheels[0].a)
