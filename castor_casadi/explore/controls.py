"""The explorer's controls: one row per number a designer moves, read from and written to a `Chair`.

A control shows a chair parameter in the unit a workshop reads (angles in degrees, lengths in mm, grade
and cross-slope in per cent) and writes it back through ``Chair.with_``, which checks it (a refused value
raises castor_casadi.parameters.ParameterError naming the parameter, the value and the allowed range). The
list is derived from the chair: every castor's cant, rake, bank, trails and stem; the push position; the
occupant (mass, centre of mass; its height in springs mode); the floor (friction limit, and the floor's
grade and cross-slope where the chair's Environment has them); the speed. The centre of mass of a chair
in shares mode is set through its load shares (castor_casadi.chair.statics.shares_for_centre).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..chair import Environment
from ..parameters import ParameterError
from .library import shares_for_centre

#: shown unit -> (to SI, from SI)
SCALES = {"°": (math.radians, math.degrees), "mm": (lambda x: x / 1000, lambda x: 1000 * x),
          "%": (lambda x: math.atan(x / 100), lambda x: 100 * math.tan(x)), "": (float, float),
          "kg": (float, float), "m/s": (float, float), "1/m": (float, float)}


@dataclass(frozen=True)
class Control:
    """A number on the page: ``key`` (the chair's p entry, ``a_G``/``b_G``, or a view setting), its label,
    the unit shown, the slider's range and step (in the shown unit) and a one-line help."""
    key: str
    label: str
    unit: str
    start: float
    end: float
    step: float
    group: str
    help: str = ""
    view: bool = False          # a setting of the page (not of the chair)

    def to_si(self, shown: float) -> float:
        return SCALES[self.unit][0](float(shown))

    def shown(self, si: float) -> float:
        return SCALES[self.unit][1](float(si))


CASTOR = (("phi_x", "cant φx", "°", -20, 20, 0.1, "rotation of the swivel axis about b1 (Eq. A.2)"),
          ("phi_y", "rake φy", "°", -20, 20, 0.1, "rotation of the swivel axis about b2 (Eq. A.2)"),
          ("sigma", "bank σ", "°", -20, 20, 0.1, "rotation of the wheel's spin axis about the fork's f1"),
          ("L_ex", "trail L_ex", "mm", -50, 150, 0.5, "the wheel centre behind the stem's lower end F"),
          ("L_ey", "lateral trail L_ey", "mm", -80, 80, 0.5, "the wheel centre beside F along the fork's f2"),
          ("L_df", "stem L_df", "mm", 0, 400, 1, "the swivel axis from the connection D to F"))
#: view settings: the curvature band of the plots, the stability's speed band
KAPPA_MAX = Control("kappa_max", "curvature band |1/r| ≤", "1/m", 0.1, 6.0, 0.1, "plots",
                    "the band of the M_P and push-line plots (right turns > 0)", view=True)
V_MAX = Control("v_max", "stability up to", "m/s", 0.5, 5.0, 0.1, "stability",
                "the top of the speed band of the hands-off stability (from 0.3 m/s)", view=True)
SLOPES = (("grade", "grade (uphill > 0)", "along the direction of travel"),
          ("cross_slope", "cross-slope (falls to the right > 0)", "across the direction of travel"))
SLOPES_BY_KEY = {k: label for k, label, _ in SLOPES}


def controls(chair) -> list[Control]:
    """The controls of ``chair``, grouped (castors first), each range widened to hold the chair's value."""
    out = []
    for c in chair.castors:
        out += [Control(f"{c.name}.{k}", label, unit, lo, hi, step, f"castor {c.name}", text)
                for k, label, unit, lo, hi, step, text in CASTOR]
    out.append(Control("b_P", "push position b_P", "mm", -700, 700, 1, "push",
                       "where the caregiver holds the bar, b2 from B (right > 0)"))
    axle = chair.wheels[0].a
    front = max(c.a_f for c in chair.castors)
    out += [Control("m_wc", "mass of chair and occupant", "kg", 20, 250, 0.5, "occupant", "m_wc"),
            Control("a_G", "centre of mass forward a_G", "mm", 1000 * axle, 1000 * front, 1, "occupant",
                    "b1 from B (shares mode: sets the load shares)"),
            Control("b_G", "centre of mass right b_G", "mm", -300, 300, 1, "occupant",
                    "b2 from B (shares mode: sets the load shares)")]
    if chair.load_mode == "springs":
        out.append(Control("h_G", "centre of mass height h_G", "mm", 0, 1000, 5, "occupant",
                           "above the floor (load transfer in turns)"))
    out.append(Control("mu", "friction limit μ", "", 0.05, 1.5, 0.01, "floor",
                       "|F_t| > μ F_n is flagged (a tyre that would slide)"))
    fields = {f.name for f in dataclasses.fields(Environment)}
    out += [Control(k, label, "%", -10, 10, 0.1, "floor", text) for k, label, text in SLOPES if k in fields]
    out += [Control("v_wc", "speed v_wc", "m/s", 0.1, 3.0, 0.05, "use", "forward speed of B"), KAPPA_MAX, V_MAX]
    return [_holding(c, c.shown(value_of(chair, c.key))) if not c.view else c for c in out]


def _holding(c: Control, value: float) -> Control:
    if not math.isfinite(value):
        return c
    return dataclasses.replace(c, start=min(c.start, value), end=max(c.end, value))


def value_of(chair, key: str) -> float:
    """The SI value of a control's chair parameter."""
    if key in ("a_G", "b_G"):
        return float(getattr(chair, key))
    if key in SLOPES_BY_KEY:
        return float(getattr(chair.environment, key))
    return float(chair.values()[chair.entry(key)])


def changed(chair, control: Control, shown: float):
    """``chair`` with the control's parameter at ``shown`` (the control's unit); a refused value raises
    ParameterError naming the parameter as the page shows it."""
    try:
        si = control.to_si(shown)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{control.label} = {shown!r} {control.unit}: not a number") from exc
    if not math.isfinite(si):
        raise ParameterError(f"{control.label} = {shown!r} {control.unit}: allowed: finite numbers")
    try:
        if control.key in ("a_G", "b_G") and chair.load_mode == "shares":
            a, b = (si if control.key == k else getattr(chair, k) for k in ("a_G", "b_G"))
            shares = shares_for_centre(chair, a, b)
            try:
                return chair.with_(**shares)
            except ParameterError as exc:
                listed = ", ".join(f"{k} = {v:.4g}" for k, v in shares.items())
                raise ParameterError(f"G at (a_G, b_G) = ({1000 * a:.1f}, {1000 * b:.1f}) mm needs the load shares "
                                     f"{listed}: {exc}") from None
        return chair.with_(**{control.key: si})
    except ParameterError as exc:
        raise ParameterError(f"{control.label} = {shown:g} {control.unit} refused: {exc}") from None
