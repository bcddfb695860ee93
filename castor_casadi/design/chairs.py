"""The chair a design works on, and the chairs it is compared with (docs/optimiser.md, "Any chair").

- `as_chair`: a built-in name, a chair file, a `Chair` or the thesis's `Parameters` (bound to its chair,
  `Chair.from_parameters`) as a `Chair`; `thesis_view` is the way back for a thesis-shaped chair.
- Names: the optimiser speaks the chair's p entries (``f1.phi_x``, ``b_P``); `display` writes them as a
  user of a one-castor chair does (``phi_x``), `modified_castors` are the castors a design changes.
- The occupant's load as one number, the **load fraction** P (the thesis's P_f): the share of the weight
  that the castors carry at rest. In shares mode the castors' shares are scaled to P together and the
  fixed wheels' to 1 - P (each keeps its part of its group: G moves along the line between the castors'
  and the wheels' centres of load; the thesis chair: castor P_f, rear wheels (1 - P_f)/2 each). In springs
  mode the loads follow from the springs and G: the centre of mass moves along b1 (a_G) until the castors'
  rest loads (`Chair.rest_loads`) carry P of the total.
- The **castor view**: a castor's own geometry on the thesis's legacy p (`castor_parameters`,
  `castor_vector`), for the functions that live in a castor's frame (the swivel-turn statics, the wheel's
  clearance under D, the drawing): they read the castor's fields, its load share and gravity only.
- `reference_of` / `thesis_of`: the same chair with every modified castor upright, pushed from behind, and
  with the thesis's recommended castor.
"""
from __future__ import annotations

import numpy as np

from ..chair.builtins import THESIS_CHANGES
from ..parameters import P_NAMES, Parameters

#: A castor's geometry a designer builds (rad, m), the decision variables of the buildable-geometry block.
GEOMETRY = ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")
#: The reference castor: upright, no lateral trail; the reference chair is pushed from behind (b_P = 0).
UPRIGHT = {"phi_x": 0.0, "phi_y": 0.0, "sigma": 0.0, "L_ey": 0.0}
#: The thesis's design (Section IV: cant 0.05 rad, rake 0.1 rad, no bank) on the castor of Table II.
THESIS_CASTOR = ("L_ex", "L_ey", "L_df")


def as_chair(design=None):
    """A `Chair` from a built-in name or chair file (str or path), a Chair, or thesis `Parameters`
    (None: the thesis chair, Table II)."""
    from ..chair import Chair, builtin, load_chair
    if design is None:
        return builtin("thesis")
    if isinstance(design, Parameters):
        return Chair.from_parameters(design, "thesis")
    if isinstance(design, Chair):
        return design
    if hasattr(design, "__fspath__") or isinstance(design, str):
        return load_chair(design)
    raise TypeError(f"design: expected a chair name, a chair file, a Chair or Parameters, got "
                    f"{type(design).__name__}")


def thesis_shaped(chair) -> bool:
    return chair.thesis_shape_problem() == ""


def thesis_view(chair) -> Parameters:
    """The thesis `Parameters` of a thesis-shaped chair (the binding for the thesis API); else ChairError."""
    return chair.to_parameters()


def display(chair, entry: str) -> str:
    """A p entry as a user of this chair writes it: ``phi_x`` on a one-castor chair, ``f1.phi_x`` else."""
    if len(chair.castors) == 1 and entry.startswith(chair.castors[0].name + "."):
        return entry.split(".", 1)[1]
    return entry


def castor_of(entry: str) -> str | None:
    """The component an entry ``NAME.PARAM`` belongs to (None for a chair-level entry)."""
    return entry.split(".", 1)[0] if "." in entry else None


def marked_castors(chair) -> tuple:
    """The castors a design changes as the chair says: those marked ``modify = true`` (a chair file's
    [[castor]] key) when any castor is marked either way, else those whose geometry differs from upright
    (phi_x, phi_y, sigma or L_ey not zero); () when neither says."""
    if any(c.modify is not None for c in chair.castors):
        return tuple(c.name for c in chair.castors if c.modify)
    return tuple(c.name for c in chair.castors if any(getattr(c, g) != 0.0 for g in UPRIGHT))


def modified_castors(chair) -> tuple:
    """The castors a design changes (`marked_castors`), else the first castor."""
    return marked_castors(chair) or (chair.castors[0].name,)


# --- the occupant's load as one number --------------------------------------------------------------------
def load_entries(structure) -> tuple:
    """The p entries a load fraction sets: every support's share (shares mode) or a_G (springs mode)."""
    if structure.load_mode == "springs":
        return ("a_G",)
    return tuple(f"{n}.share" for n in structure.castors + structure.wheels)


def _castor_fraction(chair) -> float:
    loads = chair.rest_loads()
    return sum(loads[c.name] for c in chair.castors) / sum(loads.values())


def load_fraction(chair) -> float:
    """The share of the weight the castors carry at rest (the thesis's P_f)."""
    if chair.load_mode == "springs":
        return float(_castor_fraction(chair))
    return float(sum(c.support.fraction for c in chair.castors))


def load_values(chair, P: float | None) -> dict:
    """p entry -> value of `load_entries` for load fraction P (None: the chair's own)."""
    from ..chair import ChairError
    if P is None:
        values = chair.values()
        return {k: values[k] for k in load_entries(chair.structure)}
    if not 0 < P < 1:
        raise ChairError(f"load fraction P_f = {P!r}; allowed: (0, 1)")
    if chair.load_mode == "springs":
        a0, f0 = chair.a_G, _castor_fraction(chair)              # rest loads are affine in a_G
        f1 = _castor_fraction(chair.with_(a_G=a0 + 0.1))
        if abs(f1 - f0) < 1e-12:
            raise ChairError(f"chair {chair.name}: moving G does not change the castors' load")
        return {"a_G": float(a0 + 0.1 * (P - f0) / (f1 - f0))}
    castors = sum(c.support.fraction for c in chair.castors)
    wheels = sum(w.support.fraction for w in chair.wheels)
    out = {f"{c.name}.share": P * (c.support.fraction / castors) for c in chair.castors}
    return out | {f"{w.name}.share": (1.0 - P) * (w.support.fraction / wheels) for w in chair.wheels}


def with_load(chair, P: float | None):
    """The chair with load fraction P (None: unchanged)."""
    return chair if P is None else chair.with_(**load_values(chair, P))


# --- the castor view: a castor on the thesis's legacy p ----------------------------------------------------
def _thesis_name(field: str) -> str:
    from ..chair import Castor
    return Castor.THESIS_NAMES.get(field, field)


def castor_parameters(chair, name: str) -> Parameters:
    """Castor ``name`` of the chair as the thesis chair's one castor (its geometry, tyre, masses, mount and
    load share; the chair's body, floor and use): for the castor-local functions (module docstring). In
    springs mode its share is its rest load's fraction."""
    from ..chair import Castor
    from ..chair.chair import CASTOR_ENTRIES, THESIS_FIELDS
    c = chair.component(name)
    values = {_thesis_name(f): getattr(c, f) for f in CASTOR_ENTRIES if f not in Castor.NOT_IN_THESIS}
    for part in (chair.body, chair.environment, chair.use):
        values |= {n: getattr(part, n) for n in THESIS_FIELDS if hasattr(part, n) and getattr(part, n) is not None}
    outer = max(chair.wheels, key=lambda w: abs(w.b))
    share = c.support.fraction if chair.load_mode == "shares" else chair.rest_loads()[name] / sum(
        chair.rest_loads().values())
    values |= dict(b_r1=abs(outer.b), r_r=outer.r, P_f=float(min(max(share, 1e-6), 1 - 1e-6)))
    return Parameters(**values)


def castor_vector(p, layout, name: str, load: bool = True):
    """The thesis p (SX, `P_NAMES`) of castor ``name`` built from the chair's p (SX, ``layout``): the
    castor's entries, the chair-level ones, P_f = its share (shares mode; ``load`` False or springs mode: a
    free symbol); the entries a castor's frame does not see are free symbols too. Returns (p_thesis, the
    free symbols): a Function of p_thesis must not depend on them (`castor_function` checks)."""
    import casadi as ca
    from ..chair.chair import CASTOR_ENTRIES
    field = {_thesis_name(f): f for f in CASTOR_ENTRIES}
    out, free = [], []
    for n in P_NAMES:
        entry = f"{name}.{field[n]}" if n in field else f"{name}.share" if n == "P_f" and load else n
        if entry in layout.names:
            out.append(p[layout.index(entry)])
        else:
            s = ca.SX.sym(f"unused_{n}")
            free.append(s)
            out.append(s)
    return ca.vertcat(*out), ca.vertcat(*free)


def castor_function(f, p, layout, name: str, *args, load: bool = True, out: int | None = None):
    """``f(*args, p_thesis)`` for castor ``name`` (SX; ``out``: that output only), refusing a result that
    reads an entry the castor's frame does not give (`castor_vector`)."""
    import casadi as ca
    pc, free = castor_vector(p, layout, name, load)
    res = f(*args, pc)
    if out is not None:
        res = res[out]
    outs = res if isinstance(res, (list, tuple)) else [res]
    if free.numel() and any(ca.depends_on(o, free) for o in outs):
        raise RuntimeError(f"{f.name()}: castor {name}'s function reads a parameter the chair does not give")
    zero = ca.SX.zeros(free.numel())
    subst = [ca.substitute(o, free, zero) for o in outs]
    return subst if isinstance(res, (list, tuple)) else subst[0]


def castor_vector_value(chair, name: str) -> np.ndarray:
    """The numbers of `castor_vector` (the thesis p of `castor_parameters`)."""
    return castor_parameters(chair, name).to_vector()


# --- the chairs a design is compared with ----------------------------------------------------------------
def _changes(chair, castors, changes: dict) -> dict:
    return {f"{c}.{k}": v for c in castors for k, v in changes.items()}


def reference_of(design, castors=None):
    """The reference chair: every modified castor (``castors``, default `modified_castors`) upright with no
    lateral trail (UPRIGHT), pushed from behind at b_P = 0. The same type as ``design`` (thesis
    Parameters or a Chair)."""
    if isinstance(design, Parameters):
        return design.with_(**UPRIGHT, b_P=0.0)
    castors = modified_castors(design) if castors is None else castors
    return design.with_(**_changes(design, castors, UPRIGHT), b_P=0.0)


def thesis_of(design, castors=None, swivel: str = "multibody"):
    """The thesis's design on the same chair: THESIS_CHANGES and the Table II castor (THESIS_CASTOR) on every
    modified castor, pushed at its own zero-moment push position of the straight line on a hard floor
    (Eq. 22). The same type as ``design``."""
    from . import steady
    table = Parameters()
    castor = THESIS_CHANGES | {n: getattr(table, n) for n in THESIS_CASTOR}
    if isinstance(design, Parameters):
        thesis = design.with_(**castor)
    else:
        castors = modified_castors(design) if castors is None else castors
        thesis = design.with_(**_changes(design, castors, castor))
    state = steady.solve(as_chair(thesis).on("hard"), 0.0, swivel=swivel)
    if state.b_P is None:
        raise ValueError("the thesis design has no zero-moment push position: F_P = 0 on a hard floor")
    return thesis.with_(b_P=state.b_P)
