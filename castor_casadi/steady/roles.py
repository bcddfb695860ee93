"""The parameters of a chair model's vector p by role: chair-level, per castor, per fixed wheel.

A chair model's p is either the *chair binding* (``structure.p_layout()``: chair-level entries by their
thesis names, ``NAME.PARAM`` per castor and fixed wheel) or the *thesis binding* (the legacy
``parameters.P_LAYOUT``: castor ``f1``'s parameters by their thesis names, a_f = a_f1, b_f = b_f1, share
P_f; rear wheels ``r1`` at (0, +b_r1) and ``r2`` at (0, -b_r1), radius r_r, shares (1 - P_f)/2 each;
docs/chairs.md). `Roles` reads either by role, on SX and on numpy vectors alike (plain indexing and
arithmetic), so that the steady-state equations and the checks of its results are written once. It
needs the p layout and the component names only, not the symbolic model.
"""
from __future__ import annotations

#: the thesis binding's rear wheels: name -> sign of b (b = sign * b_r1)
THESIS_WHEELS = {"r1": 1.0, "r2": -1.0}
_THESIS_CASTOR = {"a_f": "a_f1", "b_f": "b_f1", "share": "P_f"}


class Roles:
    """Role-based reads of a parameter vector in ``layout`` (a Layout) for the castors ``castors`` and the
    fixed wheels ``wheels`` (names, in order; the thesis binding's wheels are r1, r2)."""

    def __init__(self, layout, castors, wheels=None):
        self.layout = layout
        self.castors = tuple(castors)
        self.thesis = f"{self.castors[0]}.a_f" not in layout
        if self.thesis:
            if len(self.castors) != 1 or "a_f1" not in layout:
                raise ValueError("a chair model's p is neither the chair binding (NAME.PARAM entries) nor "
                                 "the thesis binding (one castor, parameters.P_LAYOUT)")
            self.wheels = tuple(THESIS_WHEELS)
        else:
            if wheels is None:                   # fixed wheels: the NAME of every NAME.a that is no castor
                wheels = [n[:-2] for n in layout.names if n.endswith(".a") and n[:-2] not in self.castors]
            self.wheels = tuple(wheels)

    @classmethod
    def of(cls, m) -> "Roles":
        """The roles of chair model ``m`` (``m.layouts["p"]``, ``m.castors``, ``m.wheels`` where it has them)."""
        return cls(m.layouts["p"], m.castors, getattr(m, "wheels", None))

    def chair(self, p, name):
        return p[self.layout.index(name)]

    def castor(self, p, castor, name):
        if self.thesis:
            return p[self.layout.index(_THESIS_CASTOR.get(name, name))]
        return p[self.layout.index(f"{castor}.{name}")]

    def wheel(self, p, wheel, name):
        """``a``, ``b``, ``r`` or ``share`` of fixed wheel ``wheel``."""
        if self.thesis:
            if name == "a":
                return 0.0 * p[self.layout.index("b_r1")]
            if name == "b":
                return THESIS_WHEELS[wheel] * p[self.layout.index("b_r1")]
            if name == "r":
                return p[self.layout.index("r_r")]
            if name == "share":
                return (1 - p[self.layout.index("P_f")]) / 2
            raise KeyError(name)
        return p[self.layout.index(f"{wheel}.{name}")]
