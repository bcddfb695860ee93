"""One registry of the project's vector layouts: every vector declared once, entry by entry.

An `Entry` names one component of a vector: its name (the key used in code, CSV/JSON headers and the C
macros), SI unit, thesis symbol, the thesis equation it comes from, and a one-line meaning. A `Layout` is
an ordered tuple of entries; vectors are built (`pack`) and read (`unpack`, `index`) by name, and every
table that prints a unit (the generated C header, the CSV headers, the ``params`` table, docs/layouts.md)
reads it here.

Vectors declared here: q and q_dot (`Q`, `QD`), the multipliers lambda of both caregiver modes
(`LAMBDA["constraint" | "free"]`), the reactions (`REACTION`), the steady unknowns `W`, residuals `R`
and outputs `OUT` (with `STEADY_DERIVED`, the steady-state quantities derived from OUT for the CLI), and
the simulation's extra columns (`SIMULATION`). The parameter vector p is declared in
`castor_casadi.parameters` (`P_LAYOUT`, from the Parameters field metadata); `layouts()` lists them all.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Entry:
    """One component of a vector: name, SI unit ("-": dimensionless), thesis symbol, equation, meaning."""
    name: str
    unit: str
    symbol: str = ""
    equation: str = ""
    doc: str = ""


class Layout:
    """An ordered, named vector layout. ``entries`` is a tuple of `Entry`; the lookups follow it."""

    def __init__(self, name: str, entries, doc: str = ""):
        self.name, self.doc = name, doc
        self.entries = tuple(entries)

    @property
    def entries(self) -> tuple:
        return self._entries

    @entries.setter
    def entries(self, entries) -> None:
        entries = tuple(entries)
        index = {e.name: i for i, e in enumerate(entries)}
        if len(index) != len(entries):
            raise ValueError(f"layout {self.name}: duplicate entry names")
        self._entries, self._index = entries, index

    @property
    def names(self) -> tuple:
        return tuple(e.name for e in self._entries)

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"layout {self.name} has no entry {name!r}; entries: "
                           f"{', '.join(self.names)}") from None

    def __getitem__(self, name: str) -> Entry:
        return self._entries[self.index(name)]

    def __contains__(self, name) -> bool:
        return name in self._index

    def unit(self, name: str) -> str:
        return self[name].unit

    def units(self) -> dict:
        return {e.name: e.unit for e in self._entries}

    def header(self, fmt: str = "{name} [{unit}]") -> list[str]:
        """Column headers, by default ``name [unit]``."""
        return [fmt.format(name=e.name, unit=e.unit) for e in self._entries]

    def pack(self, mapping) -> np.ndarray:
        """The vector from a mapping name -> value (every entry, nothing else)."""
        extra = set(mapping) - set(self._index)
        missing = [n for n in self.names if n not in mapping]
        if extra or missing:
            raise KeyError(f"layout {self.name}: " + "; ".join(
                ([f"missing {', '.join(missing)}"] if missing else [])
                + ([f"unknown {', '.join(sorted(extra))}"] if extra else [])))
        return np.array([mapping[n] for n in self.names], float)

    def unpack(self, vector) -> dict:
        """name -> value of a vector (or of the rows of an array) in this layout."""
        vector = np.asarray(vector)
        if vector.shape[:1] != (len(self._entries),):
            raise ValueError(f"layout {self.name} has {len(self._entries)} entries, the vector "
                             f"{vector.shape[0] if vector.ndim else 'a scalar'}")
        return {e.name: vector[i] for i, e in enumerate(self._entries)}

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Layout({self.name!r}, {', '.join(self.names)})"


def _e(name, unit, symbol, equation, doc):
    return Entry(name, unit, symbol, equation, doc)


# --- kinematics: generalized coordinates (Eq. 2) ------------------------------------------------------
Q = Layout("q", [
    _e("x_B", "m", "x_B", "Eq. 2, A.18", "chair position B along n1"),
    _e("y_B", "m", "y_B", "Eq. 2, A.18", "chair position B along n2"),
    _e("zeta_z", "rad", "zeta_z", "Eq. 2, A.1", "chair yaw about b3 (down; positive turns right)"),
    _e("theta", "rad", "theta", "Eq. 2, A.5", "castor wheel rotation (positive rolls forward)"),
    _e("delta", "rad", "delta", "Eq. 2, A.3", "castor swivel angle"),
    _e("z_D", "m", "z_D", "Eq. 2, A.19",
       "coordinate of the castor connection D along b3 (down; negative above the ground)"),
], "generalized coordinates q (Eq. 2); q_dd uses the same layout")

def rate_layout(q: Layout) -> Layout:
    """The layout of the rates of coordinates q: ``<name>_dot`` in ``<unit>/s``, "rate of ..."."""
    return Layout(q.name + "_dot", [Entry(e.name + "_dot", e.unit + "/s", e.symbol + "_dot", e.equation,
                                          "rate of " + e.doc) for e in q],
                  f"generalized velocities {q.name}_dot (the rates of {q.name})")


QD = rate_layout(Q)

#: the "springs" load mode's coordinates (issue 10; not in the thesis): the chair's heave, pitch and roll
#: (R_NB = Rz(zeta_z) Ry(zeta_y) Rx(zeta_x)) and each fixed wheel's slider (suffixed with the wheel's name)
SPRINGS_Q = {e.name: e for e in (
    _e("z_B", "m", "z_B", "", "heave of the chair: B along n3 (down) from the reference pose (springs mode)"),
    _e("zeta_y", "rad", "zeta_y", "", "pitch of the chair about b2 (springs mode; positive lifts the front)"),
    _e("zeta_x", "rad", "zeta_x", "", "roll of the chair about b1 (springs mode; positive lowers the right)"),
    _e("z_H", "m", "z_H", "", "hub of a fixed wheel along b3 from its mount (down; springs mode)"),
)}

#: a castor's compliances' coordinates (issue 20; not in the thesis; suffixed like the castor's others): the
#: lateral slide of a sprung mount and the lateral impulse of a relaxing tyre, whose rate is the tyre's force
COMPLIANCE_Q = {e.name: e for e in (
    _e("y_D", "m", "y_D", "", "lateral (b2) slide of the castor's mount D on its spring k_lat (sprung mount)"),
    _e("J_t", "N s", "J_t", "", "lateral impulse of the relaxing tyre, the integral of F_t (ignorable); its rate "
                                "J_t_dot is the tyre's lateral force F_t along t"),
)}

# --- constraints: multipliers lambda (Eq. 48, A.113-A.114) --------------------------------------------
_LAMBDA_ALL = (
    _e("normal", "N", "lambda_n", "Eq. 39, A.113", "contact point on the ground; F_n = -lambda_normal"),
    _e("longitudinal", "N", "lambda_l", "Eq. 40, A.114",
       "no slip of the castor along l (material contact point)"),
    _e("tangent", "N", "lambda_t", "Eq. 41, A.114", "no slip of the castor along t; F_t = -lambda_tangent "
                                                   "(Eq. 54)"),
    _e("B_tangent", "N", "lambda_B", "Eq. 42, A.114",
       "no side slip of the rear axle at B; -lambda_B_tangent is the rear wheels' lateral force"),
    _e("fixed_velocity", "N", "lambda_v", "Eq. 43", "caregiver keeps v_wc; F_P = -lambda_fixed_velocity (Eq. 55)"),
    _e("fixed_rotation", "N m", "lambda_zeta", "Eq. 44",
       "caregiver keeps the yaw rate v_wc kappa; M'_P = -lambda_fixed_rotation (Eq. 56)"),
)
LAMBDA = {
    "constraint": Layout("lambda", _LAMBDA_ALL, "multipliers lambda of the uniform-motion mode (Eqs. 39-44)"),
    "free": Layout("lambda_free", _LAMBDA_ALL[:4], "multipliers lambda of the free-input mode (Eqs. 39-42)"),
}

# --- reactions (castor_reactions) ------------------------------------------------------------------------
REACTION = Layout("reactions", [
    _e("F_t", "N", "F_t", "Eq. 54", "lateral force of the ground on the castor along t (positive right)"),
    _e("F_P", "N", "F_P", "Eq. 55", "push force along b1 (free-input mode: the applied one)"),
    _e("M_prime_P", "N m", "M'_P", "Eq. 56, Eq. 20", "free moment about b3 when pushing at b_P = 0"),
], "reactions: model Function 'reactions' and the simulation's reaction columns")

# --- steady state: unknowns, residuals, outputs ------------------------------------------------------
W = Layout("w", [Q["delta"], Q["z_D"], QD["theta_dot"]]
           + [Entry("lambda_" + e.name, e.unit, e.symbol, e.equation, e.doc) for e in LAMBDA["constraint"]],
           "steady-state unknowns w: delta, z_D, theta_dot and the multipliers of the uniform-motion mode")

R = Layout("residual", [
    _e("contact", "m", "C_h", "Eq. 39", "contact point on the ground"),
    _e("no_slip_l", "m/s", "C_nh,l", "Eq. 40", "no slip along l"),
    _e("no_slip_t", "m/s", "C_nh,t", "Eq. 41", "no slip along t"),
    *(_e("eom_" + e.name, "-" if e.unit == "m" else "m", "", "Eq. 48",
         f"Eq. 48 row {e.name} divided by m_wc g") for e in Q),
], "steady-state residuals (Eqs. 39-41 and Eq. 48 with q_dd of uniform circular motion, divided by m_wc g)")

OUT = Layout("steady_out", [
    Q["delta"], Q["z_D"], QD["theta_dot"],
    REACTION["F_t"],
    _e("F_l", "N", "F_l", "Eq. 10", "longitudinal force of the ground on the castor along l"),
    _e("F_n", "N", "F_n", "Eq. 6", "normal force of the ground on the castor (positive up)"),
    REACTION["F_P"], REACTION["M_prime_P"],
    _e("M_minus_P", "N m", "M'_{-P}", "Eq. 19, Eq. 21", "moment the caregiver resists, -M'_P"),
    _e("F_rear_lateral", "N", "F_B2,r", "Eq. 42", "lateral force of the ground on both rear wheels along b2"),
    _e("F_B1_D", "N", "F_B1,D", "Eq. 30", "castor force on the chair at D along b1"),
    _e("F_B2_D", "N", "F_B2,D", "Eq. 31", "castor force on the chair at D along b2"),
    _e("M_B3_D", "N m", "M_B3,D", "Eq. 32", "castor moment on the chair about b3 at D"),
    _e("F_P_inertial", "N", "", "Eq. 15", "F_P term: centripetal force of the chair"),
    _e("F_P_castor", "N", "", "Eq. 15", "F_P term: the castor's force -F_B1,D"),
    _e("F_P_rear_rolling", "N", "", "Eq. 15", "F_P term: rear rolling resistance"),
    _e("F_P_castor_inertia", "N", "", "Eq. 15", "F_P term: castor inertia (0 for a massless castor)"),
    _e("M_B3_D_term", "N m", "", "Eq. 21", "M'_{-P} term: castor moment M_B3,D"),
    _e("b_f1_F_B1_D_term", "N m", "", "Eq. 21", "M'_{-P} term: -b_f1 F_B1,D"),
    _e("a_f1_F_B2_D_term", "N m", "", "Eq. 21", "M'_{-P} term: a_f1 F_B2,D"),
    _e("M_inertial_term", "N m", "", "Eq. 21", "M'_{-P} term: centripetal force of the chair"),
    _e("M_rear_rolling_term", "N m", "", "Eq. 21", "M'_{-P} term: rear rolling resistance"),
    _e("M_castor_inertia_term", "N m", "", "Eq. 21", "M'_{-P} term: castor inertia"),
    _e("stability", "1/s", "", "", "d delta_dot / d delta on the contact manifold (negative: stable)"),
    _e("trailing", "m/s", "", "", "theta_dot L_ex: positive when the wheel trails its stem"),
    _e("residual", "-", "", "", "max-norm of the scaled steady-state residual"),
], "steady-state outputs (steady_outputs, the sweep, the C castor_steady)")

STEADY_DERIVED = Layout("steady_derived", [
    _e("b_P", "m", "b_P", "Eq. 22", "push position that needs no free moment, M'_{-P} / F_P"),
    _e("M_P", "N m", "M_P", "Eq. 20", "free moment needed when pushing at the configured b_P"),
    _e("eigenvalue", "1/s", "", "", "the same as stability"),
    _e("stable", "-", "", "", "true where eigenvalue < 0"),
    _e("branch", "-", "", "", "trailing or leading"),
    _e("flags", "-", "", "", "bit mask of castor_casadi.steady.checks.FLAGS"),
], "steady-state quantities derived from the outputs (steady --json / --csv)")

SIMULATION = Layout("simulation", [
    _e("t", "s", "t", "", "time"),
    _e("E", "J", "T + V", "A.123-A.125", "kinetic plus potential energy"),
], "the simulation's columns besides q, q_dot, lambda and the reactions")


def steady_unit(name: str) -> str:
    """Unit of a steady-state output or derived quantity (the keys of steady --json)."""
    return (OUT if name in OUT else STEADY_DERIVED).unit(name)


def layouts() -> dict:
    """Every layout of the project by its name (p from castor_casadi.parameters)."""
    from .parameters import P_LAYOUT
    return {lay.name: lay for lay in (P_LAYOUT, Q, QD, LAMBDA["constraint"], LAMBDA["free"], REACTION, W, R,
                                      OUT, STEADY_DERIVED, SIMULATION)}


def docs_table() -> str:
    """docs/layouts.md: every layout as a table (written by `python -m castor_casadi.layout`)."""
    lines = ["# Vector layouts", "",
             "Generated from `castor_casadi/layout.py` and the Parameters field metadata by "
             "`python -m castor_casadi.layout`; a test checks that this file is up to date. Indices are "
             "0-based (the C macros `CASTOR_<VECTOR>_<NAME>` of generated/castor_model.h); units SI.", ""]
    for lay in layouts().values():
        lines += [f"## `{lay.name}` ({len(lay)} entries)", "", lay.doc[:1].upper() + lay.doc[1:] + ".", "",
                  "| index | name | unit | symbol | equation | meaning |", "|---|---|---|---|---|---|"]
        for i, e in enumerate(lay):
            cells = [str(i), f"`{e.name}`", e.unit, e.symbol, e.equation, e.doc]
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    from pathlib import Path

    from .io import open_output
    target = Path(__file__).resolve().parents[1] / "docs" / "layouts.md"
    with open_output(target) as fh:
        fh.write(docs_table())
    print(f"wrote {target}")
