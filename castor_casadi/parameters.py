"""Design, environment and use parameters (thesis Tables I and II).

Every field is named after its thesis symbol and is in SI units. `Parameters` is frozen and validated
on construction; `Parameters.table_ii()` is the thesis's default chair. The order of `P_NAMES` is the
layout of the parameter vector ``p`` that every CasADi Function and the generated C take as input
(documented once, in docs/conventions.md, and in the generated header).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .layout import Entry, Layout

INF = math.inf
HALF_PI = math.pi / 2


class ParameterError(ValueError):
    """A parameter value, name or file that is refused; the message names parameter, value and range."""


def _p(default, unit, group, symbol, lo=-INF, hi=INF, lo_open=False, hi_open=False, doc=""):
    return field(default=default, metadata=dict(unit=unit, group=group, symbol=symbol, lo=lo, hi=hi,
                                                lo_open=lo_open, hi_open=hi_open, doc=doc))


@dataclass(frozen=True)
class Parameters:
    """All numbers of the model. Defaults are the thesis's Table II (castor on a hard floor, Table I)."""

    # --- design parameters (Table II) ---------------------------------------------------------
    r_w: float = _p(0.095, "m", "design", "r_w", 0, lo_open=True, doc="castor wheel radius (outer radius of the tyre)")
    r_c: float = _p(0.0, "m", "design", "r_c", 0,
                    doc="castor tyre crown (tube) radius: the tyre is a torus with centre circle r_w - r_c, "
                        "r_c < r_w; 0 is the thesis's flat disc (not in the thesis)")
    r_r: float = _p(0.28, "m", "design", "r_r", 0, lo_open=True, doc="rear wheel radius")
    L_ex: float = _p(0.05, "m", "design", "L_ex", doc="castor trail (wheel centre behind F along -r_1)")
    L_ey: float = _p(0.0, "m", "design", "L_ey", doc="lateral castor trail")
    L_df: float = _p(0.175, "m", "design", "L_df", 0, lo_open=True, doc="swivel axis (stem) length D to F")
    sigma: float = _p(0.0, "rad", "design", "sigma", -HALF_PI, HALF_PI, True, True,
                      doc="wheel bank angle, rotation of the spin axis about r_1")
    phi_x: float = _p(0.0, "rad", "design", "phi_x", -HALF_PI, HALF_PI, True, True, doc="cant angle")
    phi_y: float = _p(0.0, "rad", "design", "phi_y", -HALF_PI, HALF_PI, True, True, doc="rake angle")
    a_f1: float = _p(0.44, "m", "design", "a_f1", doc="b_1 position of castor connection D from B")
    b_f1: float = _p(0.0, "m", "design", "b_f1", doc="b_2 position of castor connection D from B")
    b_r1: float = _p(0.28, "m", "design", "b_r1", 0, lo_open=True,
                     doc="b_2 position of the right rear wheel (b_r2 = -b_r1)")
    a_P: float = _p(-0.1, "m", "design", "a_P", doc="b_1 position of push point P")
    m_wc: float = _p(1000 / 9.81, "kg", "design", "m_wc", 0, lo_open=True,
                     doc="mass of wheelchair and occupant")
    I_B3_G: float = _p(6.0, "kg m^2", "design", "I_{B3,G}", 0,
                       doc="yaw inertia of chair and occupant about G (not in Table II; only the "
                           "free-input mode depends on it)")
    m_w: float = _p(0.0, "kg", "design", "m_w", 0, doc="castor wheel mass")
    m_f: float = _p(0.0, "kg", "design", "m_f", 0, doc="castor fork mass (centre of mass at F)")
    I_w_s: float = _p(0.0, "kg m^2", "design", "I_w,s", 0, doc="wheel inertia about its spin axis s")
    I_w_d: float = _p(0.0, "kg m^2", "design", "I_w,d", 0, doc="wheel inertia about a diameter")
    I_f1: float = _p(0.0, "kg m^2", "design", "I_f,1", 0, doc="fork inertia about f_1 through F")
    I_f2: float = _p(0.0, "kg m^2", "design", "I_f,2", 0, doc="fork inertia about f_2 through F")
    I_f3: float = _p(0.0, "kg m^2", "design", "I_f,3", 0, doc="fork inertia about f_3 through F")
    # --- environment parameters (Tables I and II) ---------------------------------------------
    f_rf: float = _p(0.02, "-", "environment", "f_{r,f}", 0, doc="castor rolling resistance coefficient")
    f_rr: float = _p(0.005, "-", "environment", "f_{r,r}", 0, doc="rear wheel rolling resistance coefficient")
    g: float = _p(9.81, "m/s^2", "environment", "g", 0, lo_open=True, doc="gravity")
    mu: float = _p(0.8, "-", "environment", "mu", 0, lo_open=True,
                   doc="friction limit of the castor tyre: steady states with |F_t| > mu F_n are flagged "
                       "(not in the thesis; 0.8 is a rubber tyre on a dry hard floor)")
    # --- use variables (Table II) -------------------------------------------------------------
    v_wc: float = _p(0.8, "m/s", "use", "v_wc", doc="forward velocity of B (negative: reverse)")
    r_turn: float = _p(1000.0, "m", "use", "r_turn", doc="turn radius from B, positive for right turns")
    P_f: float = _p(1 / 3, "-", "use", "P_f", 0, 1, doc="fraction of the weight on the castor")
    b_P: float = _p(0.283, "m", "use", "b_P", doc="b_2 position of push point P")
    F_P: float = _p(0.0, "N", "use", "F_P", doc="applied push force along b_1 (free-input mode only)")
    M_P: float = _p(0.0, "N m", "use", "M_P", doc="applied free moment about b_3 (free-input mode only)")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            _check(f, getattr(self, f.name))
        if not self.r_c < self.r_w:
            raise ParameterError(f"r_c = {self.r_c!r} m is outside the allowed range [0, r_w) = [0, {self.r_w!r}) "
                                 "(the tyre's crown radius must be less than the wheel radius r_w)")
        if self.r_turn == 0:
            raise ParameterError("r_turn = 0 m is not allowed: use a non-zero turn radius "
                                 "(or a curvature kappa = 1/r_turn, where kappa = 0 is a straight line)")

    # --- derived quantities -------------------------------------------------------------------
    @property
    def a_G(self) -> float:
        """Eq. 8: a_G = a_f1 P_f."""
        return self.a_f1 * self.P_f

    @property
    def P_r(self) -> float:
        return 1.0 - self.P_f

    @property
    def kappa(self) -> float:
        """Curvature 1/r_turn (1/m), positive for right turns."""
        return 1.0 / self.r_turn

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def table_ii(cls, surface: str = "hard", **changes) -> "Parameters":
        """The thesis's default chair (Table II) on a named surface (Table I), with optional changes."""
        return cls().on(surface).with_(**changes)

    def with_(self, **changes) -> "Parameters":
        """A validated copy with some fields changed; an unknown name is refused with best matches."""
        for name in changes:
            _check_name(name)
        return dataclasses.replace(self, **{k: _as_float(k, v) for k, v in changes.items()})

    def on(self, name: str) -> "Parameters":
        """A copy with the rolling-resistance coefficients of a named floor surface (SURFACE_TABLE)."""
        return self.with_(**surface(name).coefficients)

    def to_vector(self) -> np.ndarray:
        """The parameter vector p in the order of P_NAMES (r_turn is stored as kappa = 1/r_turn)."""
        return np.array([self.kappa if n == "kappa" else getattr(self, n) for n in P_NAMES], float)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    # --- as a chair (castor_casadi.chair.Chair) has them: its p, a summary, comment lines --------------
    def p_layout(self):
        """The layout of p (P_LAYOUT: the thesis binding's legacy 32-entry vector)."""
        return P_LAYOUT

    def values(self) -> dict:
        """p entry name -> value, in the order of P_LAYOUT (kappa = 1/r_turn)."""
        return dict(zip(P_NAMES, self.to_vector().tolist()))

    def summary(self) -> str:
        """One line: what the design is (for `castor-casadi params`)."""
        return (f"thesis design (Table II's chair on the legacy p): castor f1, rear wheels r1, r2 at b = "
                f"+-{self.b_r1:g} m, shares mode; G at (a_G, b_G) = ({self.a_G:.6g}, 0) m")

    def describe(self) -> list[str]:
        """The design as ``name = value`` lines (the comments of result files)."""
        return [f"{k} = {v!r}" for k, v in self.as_dict().items()]

    # --- TOML ---------------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path) -> "Parameters":
        """Load a design. Sections [design], [environment], [use] (or top-level keys); an optional
        top-level ``surface = "hard" | "carpet"`` is applied first and explicit f_rf/f_rr override it."""
        from .limits import read_toml                  # a regular file, bounded, not empty (issue 24)
        return cls.from_mapping(read_toml(path, "a design file"), source=str(Path(path)))

    @classmethod
    def from_mapping(cls, data: dict, source: str = "mapping") -> "Parameters":
        flat = {}
        surface = data.get("surface", "hard")
        for key, value in data.items():
            if key == "surface":
                continue
            if isinstance(value, dict):
                if key not in GROUPS:
                    raise ParameterError(f"{source}: unknown section [{key}]; allowed: {', '.join(GROUPS)}")
                for name, v in value.items():
                    _check_name(name, source)
                    if _META[name]["group"] != key:
                        raise ParameterError(f"{source}: parameter {name} belongs in section "
                                             f"[{_META[name]['group']}], not [{key}]")
                    flat[name] = v
            else:
                _check_name(key, source)
                flat[key] = value
        params = cls().on(surface).with_(**flat)
        from .limits import check_model                 # the magnitudes that make the model meaningless
        check_model(params, source)
        return params

    def to_toml(self) -> str:
        lines = ["# castor_casadi design (SI units; thesis symbols, see docs/conventions.md)"]
        for group in GROUPS:
            lines.append(f"\n[{group}]")
            for f in dataclasses.fields(self):
                if f.metadata["group"] == group:
                    lines.append(f"{f.name} = {getattr(self, f.name)!r}  # {f.metadata['unit']}")
        return "\n".join(lines) + "\n"

    def save_toml(self, path) -> None:
        """Write the design as TOML (``-``: standard output), with the provenance as comments."""
        from .output import write_toml
        write_toml(path, self.to_toml())


GROUPS = ("design", "environment", "use")
_META = {f.name: f.metadata for f in dataclasses.fields(Parameters)}
FIELD_NAMES = tuple(_META)


def metadata(name: str) -> dict:
    """The metadata of a Parameters field (unit, group, symbol, lo, hi, lo_open, hi_open, doc)."""
    return dict(_META[name])



def _p_entry(name: str) -> Entry:
    """The p entry of a field, from its metadata; r_turn enters p as its curvature kappa = 1/r_turn."""
    m = _META[name]
    if name == "r_turn":
        return Entry("kappa", "1/m", "kappa", "Eq. 44 (kappa = 1/r_turn)", " ".join(Parameters.kappa.__doc__.split()))
    source = "" if "not in" in m["doc"] else "Tables I, II" if m["group"] == "environment" else "Table II"
    return Entry(name, m["unit"], m["symbol"], source, m["doc"])


#: Layout of the parameter vector p (every Function, the generated C), entry by entry from the fields.
P_LAYOUT = Layout("p", [_p_entry(n) for n in FIELD_NAMES],
                  "parameter vector p: the Parameters fields in order, r_turn entered as kappa = 1/r_turn")
P_NAMES = P_LAYOUT.names
P_INDEX = {n: i for i, n in enumerate(P_NAMES)}
N_P = len(P_NAMES)

@dataclass(frozen=True)
class Surface:
    """A floor surface: its rolling-resistance coefficients and how results name and draw it.

    ``label``: the name in a legend; ``description``: in report text; ``style``: matplotlib line
    keywords of its curves (the colour and marker tell the curves of one figure apart, the line style
    and fill the floors); ``marker``, ``marker_size``: its markers where a figure marks points by floor
    (e.g. the small-angle approximation of Fig. 8); ``colour``: its curves' colour where a figure tells
    the floors apart by colour (the straight-line optimiser's figure)."""
    name: str
    f_rf: float                     # castor rolling resistance coefficient (Eq. 10)
    f_rr: float                     # fixed (rear) wheels' rolling resistance coefficient (Eq. 9)
    label: str
    description: str
    linestyle: str = "-"
    fillstyle: str = "full"
    marker: str = "x"
    marker_size: float = 6.0
    source: str = ""
    colour: str = "k"

    @property
    def coefficients(self) -> dict:
        return {"f_rf": self.f_rf, "f_rr": self.f_rr}

    @property
    def style(self) -> dict:
        return {"linestyle": self.linestyle, "fillstyle": self.fillstyle}

    @property
    def text(self) -> str:
        """The description with its source, for reports: "hard smooth floor (Table I)"."""
        return f"{self.description} ({self.source})" if self.source else self.description


#: The floor surfaces by name: every surface is one record here (Table I's two floors: castor 10 cm
#: standard, rear wheels 28 cm pneumatic). The --surface options, the chair files' ``surface`` key, the
#: studies, their figures and reports read this registry.
SURFACE_TABLE = {s.name: s for s in (
    Surface("hard", 0.02, 0.005, "hard floor", "hard smooth floor", "-", "full", "x", 6.0, "Table I", "tab:blue"),
    Surface("carpet", 0.035, 0.015, "carpet", "carpet", "--", "none", "+", 8.0, "Table I", "tab:orange"),
)}


def surface(name: str) -> Surface:
    """The registered surface ``name`` (SURFACE_TABLE); an unknown name is refused, naming the allowed."""
    if name not in SURFACE_TABLE:
        raise ParameterError(f"surface = {name!r} is unknown; allowed: {', '.join(SURFACE_TABLE)}")
    return SURFACE_TABLE[name]


def surface_names() -> tuple:
    """The registered surfaces' names, in order."""
    return tuple(SURFACE_TABLE)


class _Coefficients(Mapping):
    """name -> {"f_rf", "f_rr"} of every registered surface: a view of SURFACE_TABLE (never a copy)."""

    def __getitem__(self, name):
        return SURFACE_TABLE[name].coefficients

    def __iter__(self):
        return iter(SURFACE_TABLE)

    def __len__(self):
        return len(SURFACE_TABLE)

    def __repr__(self):
        return f"SURFACES({dict(self)!r})"


#: The registered surfaces' coefficients by name (a view of SURFACE_TABLE).
SURFACES = _Coefficients()


def unit(name: str) -> str:
    """Unit of an entry of p (the layout's, so kappa is 1/m)."""
    return P_LAYOUT.unit(name)


def _check_name(name: str, source: str = "") -> None:
    if name not in _META:
        same_case = [n for n in FIELD_NAMES if n.lower() == name.lower()]
        hint = same_case + [n for n in difflib.get_close_matches(name, FIELD_NAMES, n=3) if n not in same_case]
        where = f"{source}: " if source else ""
        raise ParameterError(f"{where}unknown parameter {name!r}"
                             + (f"; did you mean {', '.join(hint)}?" if hint else
                                f"; known parameters: {', '.join(FIELD_NAMES)}"))


def _as_float(name: str, value) -> float:
    return as_number(name, value, _META[name]["unit"])


def as_number(name: str, value, unit: str, error=ParameterError) -> float:
    """``value`` as a float; a bool, text or anything else that is not a plain number is refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise error(f"{name} = {value!r} is not a number: give a plain number in {unit} (SI, no unit text)")
    try:
        return float(value)
    except OverflowError:                           # an integer beyond the largest double
        raise error(f"{name} = an integer of {len(str(abs(int(value))))} digits is not a number of the model: "
                    f"give a plain number in {unit} (SI, a double: at most about 1.8e308)") from None


def range_text(m) -> str:
    lo = "(" if m["lo_open"] or m["lo"] == -INF else "["
    hi = ")" if m["hi_open"] or m["hi"] == INF else "]"
    fmt = lambda x: "inf" if x == INF else "-inf" if x == -INF else f"{x:g}"
    return f"{lo}{fmt(m['lo'])}, {fmt(m['hi'])}{hi}"


_range_text = range_text


def _check(f, value) -> None:
    check_value(f.name, value, f.metadata)


def check_value(name: str, value, m, error=ParameterError) -> float:
    """``value`` as a float, refused (naming ``name``, the value, unit and range) unless it is a finite
    number in the range of the metadata ``m`` (keys unit, lo, hi, lo_open, hi_open, doc): the ranges the
    generated C's castor_p_check applies too. The model's range of its magnitude is checked where input
    enters (`castor_casadi.limits.check_model`: files, --set)."""
    value = as_number(name, value, m["unit"], error)
    if value == INF and m.get("inf"):           # a parameter whose inf means "absent" (m["inf"] says what)
        return value
    ok = math.isfinite(value)
    ok = ok and (value > m["lo"] if m["lo_open"] else value >= m["lo"])
    ok = ok and (value < m["hi"] if m["hi_open"] else value <= m["hi"])
    if not ok:
        finite = f"finite or inf: {m['inf']}" if m.get("inf") else "finite"
        raise error(f"{name} = {value!r} {m['unit']} is outside the allowed range "
                    f"{range_text(m)} ({finite}; {m['doc']})")
    return value
