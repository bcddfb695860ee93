"""The built-in chairs (issue 10; docs/chairs.md, "Built-in chairs").

- ``thesis``: Table II's three-wheeler (Chair.from_parameters(Parameters())), the default.
- ``four_wheel``: Table II's chair with two castors at (0.44, +-0.2) m: the right one (f1, b = +0.2)
  modified with the thesis's recommended design (design.summary.THESIS_CHANGES: cant phi_x = 0.05 rad,
  rake phi_y = 0.1 rad, no bank), the left one (f2) an ordinary upright castor with the same trail
  L_ex = 0.05 m (Table II's castor otherwise). The thesis's castor share P_f = 1/3 is split equally
  (1/6 each), so G stays at a_G = 0.44/3 m, b_G = 0 as in the thesis.
- ``four_wheel_both``: the same with both castors modified alike.
- ``spring_castor``: the thesis's recommendation: a four-wheeled chair (rear wheels of Table II, two ordinary
  castors at (0.44, +-0.2) m) with the modified castor added on the centre line at (0.20, 0) m on a soft
  spring whose preload sets its load. (0.20, 0) keeps its swivel circle (radius L_ex + r_w = 0.145 m)
  clear of the front castors' (0.31 m apart against 0.29 m). Springs mode, G as in the thesis (a_G =
  0.44/3 m, b_G = 0, h_G = 0). Stiffnesses a designer would use: rear pneumatic tyres 150 kN/m, ordinary
  castors (tyre, fork and frame in series) 100 kN/m, tyre damping 500 N s/m each; the modified castor's
  coil spring 10 kN/m with a 200 N s/m damper and a preload dz = 15 mm, i.e. about 150 N of its load. At
  rest (chair.rest_loads(), the loads at the contacts): f1 167 N, f2 154 N, f3 151 N, r1 267 N, r2 261 N
  (f1's cant puts its contact 13 mm left of the centre line).
"""
from __future__ import annotations

from ..parameters import Parameters
from .chair import Chair
from .components import Body, Castor, ChairError, FixedWheel, Share, Spring

#: the thesis's recommended cant, rake and bank of the castor (rad): its design, on every built-in chair
#: with modified castors
THESIS_CHANGES = {"phi_x": 0.05, "phi_y": 0.1, "sigma": 0.0}


def _modified() -> dict:
    return dict(THESIS_CHANGES)


def _thesis() -> Chair:
    return Chair.from_parameters(Parameters(), "thesis")


def _four_wheel(name: str, both: bool) -> Chair:
    thesis = _thesis()
    share = Share(thesis.castors[0].support.fraction / 2)
    right = Castor("f1", 0.44, 0.2, **_modified(), support=share)
    left = Castor("f2", 0.44, -0.2, **(_modified() if both else {}), support=share)
    return Chair(name, thesis.body, (right, left), thesis.wheels, "shares", thesis.environment, thesis.use)


def _spring_castor() -> Chair:
    thesis = _thesis()
    ordinary = Spring(k=1.0e5, c=500.0)
    castors = (Castor("f1", 0.20, 0.0, **_modified(), support=Spring(k=1.0e4, c=200.0, dz=0.015)),
               Castor("f2", 0.44, 0.2, support=ordinary), Castor("f3", 0.44, -0.2, support=ordinary))
    rear = Spring(k=1.5e5, c=500.0)
    wheels = tuple(FixedWheel(w.name, w.a, w.b, w.r, support=rear) for w in thesis.wheels)
    body = Body(a_G=thesis.a_G, b_G=0.0)
    return Chair("spring_castor", body, castors, wheels, "springs", thesis.environment, thesis.use)


#: the built-in chairs by name, each with the function that builds it: a new built-in chair is one function
#: and one row (BUILTINS, the --chair choices and docs/chairs.md's table follow)
BUILDERS = {"thesis": _thesis, "four_wheel": lambda: _four_wheel("four_wheel", False),
            "four_wheel_both": lambda: _four_wheel("four_wheel_both", True), "spring_castor": _spring_castor}
BUILTINS = tuple(BUILDERS)


def builtin(name: str) -> Chair:
    """A built-in chair by name (BUILTINS)."""
    if name in BUILDERS:
        return BUILDERS[name]()
    raise ChairError(f"chair = {name!r} is not a built-in chair; allowed: {', '.join(BUILTINS)} or a chair "
                     "file FILE.toml")
