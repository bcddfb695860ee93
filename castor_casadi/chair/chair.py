"""`Chair`: a body, castors, fixed wheels, load mode, floor and use; its structure and parameter vector.

A Chair is validated as a whole on construction (names, supports against the load mode, shares summing to
1 and the centre of mass they imply, one axle, the footprint, static determinacy in springs mode); the
rules are listed in docs/chairs.md. `ChairStructure` is what a symbolic model depends on (load mode,
component names, rigid supports); its `p_layout()` is the chair's parameter vector p, entry by entry, and
`Chair.to_vector()` the values in that layout. A chair on an inclined floor (a non-zero grade or
cross-slope) has the structure ``floor = "inclined"`` and the p entries ``grade``, ``cross_slope``; on a
level floor neither (the level model, bit for bit).
"""
from __future__ import annotations

import dataclasses
import difflib
import functools
import re
from dataclasses import dataclass

import numpy as np

from ..layout import Layout
from ..parameters import FIELD_NAMES, P_LAYOUT, Parameters, as_number
from .components import (RIGID, Body, Castor, ChairError, Compliance, Environment, FixedWheel, Rigid, Share,
                         Spring, Use, field_entry, number_fields, position, support_values)
from .statics import contact_position, rest_loads_of, support_rows

LOAD_MODES = ("shares", "springs")
TOLERANCE = 1e-9            # shares summing to 1; a given a_G, b_G against the shares; one axle

#: chair-level p entries (Parameters' own entries) and the springs mode's additions
CHAIR_ENTRIES = ("m_wc", "I_B3_G", "a_P", "b_P", "g", "f_rf", "f_rr", "mu", "v_wc", "kappa", "F_P", "M_P")
SPRINGS_ENTRIES = ("a_G", "b_G", "h_G", "I_B1_G", "I_B2_G")
#: the inclined floor's chair-level entries (castor_casadi.mechanics.floor.FLOOR_KEYS)
FLOOR_ENTRIES = ("grade", "cross_slope")
FLOORS = ("level", "inclined")
#: a castor's p entries (every castor) and its compliances' (issue 20: only those a castor has,
#: Castor.compliance.keys; a castor without any is the thesis's castor, bit for bit)
CASTOR_ENTRIES = tuple(f.name for f in number_fields(Castor) if not f.metadata.get("compliance"))
COMPLIANCE_ENTRIES = tuple(f.name for f in number_fields(Castor) if f.metadata.get("compliance"))
WHEEL_ENTRIES = tuple(f.name for f in number_fields(FixedWheel))
_SUPPORT_OF_KIND = {"share": Share, "spring": Spring, "rigid": Rigid}
_PART = {"body": Body, "environment": Environment, "use": Use}
#: plain (chair-level) parameter name -> the part that holds it
PLAIN = {f.name: part for part, cls in _PART.items() for f in number_fields(cls)}
#: the Parameters fields that are fields of the body, environment or use too (same name, same meaning)
THESIS_FIELDS = tuple(n for n in PLAIN if n in FIELD_NAMES)


@dataclass(frozen=True, repr=False)
class ChairStructure:
    """What the symbolic model of a chair depends on (hashable; models are cached by it): the load mode,
    the castors' and fixed wheels' names in order, the names of rigid supports (springs mode) and the
    castors that have compliances, (name, Compliance) pairs (issue 20: tyres that slip, sprung
    mounts, a fork's offset centre of mass; none for the thesis's castors) and the floor, "level" or
    "inclined" (the entries grade and cross_slope in p, gravity's terms along the floor in the model)."""
    load_mode: str
    castors: tuple
    wheels: tuple
    rigid: tuple = ()
    compliant: tuple = ()
    floor: str = "level"

    def __post_init__(self):
        if self.floor not in FLOORS:
            raise ChairError(f"floor = {self.floor!r}; allowed: {', '.join(FLOORS)}")

    def p_layout(self) -> Layout:
        """The layout of the chair's parameter vector p (docs/chairs.md)."""
        return _p_layout(self)

    def compliance(self, castor: str) -> Compliance:
        """The compliances of castor ``castor`` (components.RIGID: none)."""
        return dict(self.compliant).get(castor, RIGID)

    def __repr__(self) -> str:
        """The dataclass's text, the compliances and the floor named only where a chair has them (a rigid,
        level structure's text, and the names derived from it, are those of before either existed)."""
        extra = f", compliant={self.compliant!r}" if self.compliant else ""
        extra += ", floor='inclined'" if self.floor == "inclined" else ""
        return (f"ChairStructure(load_mode={self.load_mode!r}, castors={self.castors!r}, wheels={self.wheels!r}, "
                f"rigid={self.rigid!r}{extra})")

    def support_kind(self, name: str) -> str:
        if self.load_mode == "shares":
            return "share"
        return "rigid" if name in self.rigid else "spring"


@functools.lru_cache(maxsize=None)
def _p_layout(s: ChairStructure) -> Layout:
    entries = [P_LAYOUT[n] for n in CHAIR_ENTRIES]
    if s.floor == "inclined":
        entries += [field_entry(Environment, n, n) for n in FLOOR_ENTRIES]
    if s.load_mode == "springs":
        entries += [field_entry(Body, n, n) for n in SPRINGS_ENTRIES]
    for kind, names, cls, fields in (("castor", s.castors, Castor, CASTOR_ENTRIES),
                                     ("wheel", s.wheels, FixedWheel, WHEEL_ENTRIES)):
        for name in names:
            prefix = f"{kind} {name}: "
            entries += [field_entry(cls, f, f"{name}.{f}", prefix) for f in fields]
            if kind == "castor":
                entries += [field_entry(cls, f, f"{name}.{f}", prefix) for f in s.compliance(name).keys]
            support = _SUPPORT_OF_KIND[s.support_kind(name)]
            entries += [field_entry(support, attr, f"{name}.{entry}", prefix)
                        for entry, attr in support.ENTRIES.items()]
    floor = ", inclined floor" if s.floor == "inclined" else ""
    return Layout("p", entries, f"parameter vector p of a chair ({s.load_mode} mode{floor}, castors "
                                f"{', '.join(s.castors)}; wheels {', '.join(s.wheels)})")


@dataclass(frozen=True)
class Chair:
    """A chair: its body, castors and fixed wheels (tuples, in order), load mode ("shares" or "springs"),
    floor and use. The thesis's chair is ``Chair.from_parameters(Parameters())``."""
    name: str
    body: Body
    castors: tuple
    wheels: tuple
    load_mode: str = "shares"
    environment: Environment = Environment()
    use: Use = Use()

    def __post_init__(self):
        object.__setattr__(self, "castors", tuple(self.castors))
        object.__setattr__(self, "wheels", tuple(self.wheels))
        _check_chair(self)

    # --- structure and parameter vector ---------------------------------------------------------------
    @property
    def components(self) -> tuple:
        """The castors, then the fixed wheels."""
        return self.castors + self.wheels

    def component(self, name: str):
        for c in self.components:
            if c.name == name:
                return c
        raise ChairError(f"chair {self.name} has no castor or wheel {name!r}; it has "
                         f"{', '.join(c.name for c in self.components)}")

    @property
    def structure(self) -> ChairStructure:
        return self.structure_on()

    def structure_on(self, inclined: bool | None = None) -> ChairStructure:
        """The structure, on an inclined floor when ``inclined`` (default: when the chair's floor is, a
        non-zero grade or cross-slope); ``inclined=True`` on a level floor gives the model whose grade and
        cross-slope are entries of p at 0, e.g. for a sweep through the level floor."""
        inclined = self.environment.inclined if inclined is None else inclined
        return ChairStructure(self.load_mode, tuple(c.name for c in self.castors),
                              tuple(w.name for w in self.wheels),
                              tuple(c.name for c in self.components if isinstance(c.support, Rigid)),
                              tuple((c.name, c.compliance) for c in self.castors if not c.compliance.rigid),
                              "inclined" if inclined else "level")

    @property
    def inclined(self) -> bool:
        """Whether the chair stands on an inclined floor (a non-zero grade or cross-slope)."""
        return self.environment.inclined

    def p_layout(self, inclined: bool | None = None) -> Layout:
        return self.structure_on(inclined).p_layout()

    @property
    def a_G(self) -> float:
        """b_1 position of G: given (springs mode) or Eq. 8 generalised, sum of share * a (shares mode)."""
        return self.body.a_G if self.load_mode == "springs" else _shares_moment(self, "a")

    @property
    def b_G(self) -> float:
        return self.body.b_G if self.load_mode == "springs" else _shares_moment(self, "b")

    def values(self, inclined: bool | None = None) -> dict:
        """p entry name -> value, in the order of p_layout(inclined)."""
        out = {n: self.use.kappa if n == "kappa" else getattr(self.part_of(n), n) for n in CHAIR_ENTRIES}
        if self.structure_on(inclined).floor == "inclined":
            out |= {n: getattr(self.environment, n) for n in FLOOR_ENTRIES}
        if self.load_mode == "springs":
            out |= {n: getattr(self.body, n) for n in SPRINGS_ENTRIES}
        for c in self.components:
            fields = CASTOR_ENTRIES if isinstance(c, Castor) else WHEEL_ENTRIES
            out |= {f"{c.name}.{f}": getattr(c, f) for f in fields}
            if isinstance(c, Castor):
                out |= {f"{c.name}.{f}": getattr(c, f) for f in c.compliance.keys}
            out |= {f"{c.name}.{e}": v for e, v in support_values(c.support).items()}
        return out

    def without_compliances(self) -> "Chair":
        """The chair with every castor's compliances removed (C_alpha = k_lat = inf, sigma_r = c_lat = a_fc
        = 0): the rigid castors of the thesis, whose steady state the compliant chair's starts from."""
        from .components import COMPLIANCE_DEFAULTS
        if all(c.compliance.rigid for c in self.castors):
            return self
        return dataclasses.replace(self, castors=tuple(dataclasses.replace(c, **COMPLIANCE_DEFAULTS)
                                                       for c in self.castors))

    def summary(self) -> str:
        """One line: the chair's components, load mode and centre of mass (for `castor-casadi params`)."""
        return (f"chair {self.name}: {len(self.castors)} castor(s), {len(self.wheels)} fixed wheel(s), "
                f"{self.load_mode} mode; G at (a_G, b_G) = ({self.a_G:.6g}, {self.b_G:.6g}) m")

    def describe(self) -> list[str]:
        """The chair as comment lines of result files: its name and load mode, then ``entry = value``."""
        return [f"chair = {self.name!r}, load mode {self.load_mode}"] + [f"{k} = {v!r}" for k, v in
                                                                       self.values().items()]

    def part_of(self, name: str):
        """The part (body, environment or use) that holds the plain chair-level parameter ``name``."""
        return getattr(self, PLAIN["r_turn" if name == "kappa" else name])

    def to_vector(self, inclined: bool | None = None) -> np.ndarray:
        """The parameter vector p in the order of p_layout(inclined)."""
        return self.p_layout(inclined).pack(self.values(inclined))

    def rest_loads(self) -> dict:
        """Wheel name -> normal load (N) at rest: share m_wc g (shares mode), or the linearised
        equilibrium of the chair on its springs and rigid supports, loaded at the wheels' contacts
        (springs mode; castors at delta = 0; statics.py)."""
        return rest_loads_of(self)

    # --- changes ----------------------------------------------------------------------------------------
    def with_(self, **changes) -> "Chair":
        """A validated copy with parameters changed: ``NAME.PARAM`` (``f1.phi_x``, ``r1.b``, ``f2.share``,
        ``f3.k``) or a plain chair-level name (m_wc, b_P, g, f_rf, v_wc, r_turn, ...). For a chair with
        exactly one castor, the castor's parameters by plain name too (phi_x, a_f or a_f1, ...) and, in
        shares mode, P_f (castor share P_f, each fixed wheel (1 - P_f)/n); r_r sets every fixed wheel's
        radius; b_r1 the two mirrored fixed wheels' b = +-b_r1."""
        from .changes import apply_changes
        return apply_changes(self, changes)

    def entry(self, name: str) -> str:
        """The p_layout() entry a parameter name stands for (``phi_x`` -> ``f1.phi_x`` on a one-castor
        chair, ``r_turn`` -> ``kappa``, ``f2.k`` itself); for --free and the like."""
        from .changes import entry_name
        return entry_name(self, name)

    def with_vector(self, p) -> "Chair":
        """The chair with every value from a vector in its p_layout() (the inverse of to_vector())."""
        values = self.p_layout().unpack(np.asarray(p, float))
        kappa = float(values.pop("kappa"))
        if kappa != self.use.kappa:
            if kappa == 0.0:
                raise ChairError("kappa = 0 (a straight line) has no turn radius r_turn; use a small kappa")
            values["r_turn"] = 1.0 / kappa
        return self.with_(**{k: float(v) for k, v in values.items()})

    def on(self, surface: str) -> "Chair":
        """A copy on a named floor surface (Table I's f_rf, f_rr)."""
        return dataclasses.replace(self, environment=self.environment.on(surface))

    # --- chair files (files.py) -------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path) -> "Chair":
        """A chair file, or a single-castor design file (Parameters.from_toml's) as the thesis-shaped chair."""
        from .files import from_toml
        return from_toml(path)

    @classmethod
    def from_mapping(cls, data: dict, source: str = "mapping") -> "Chair":
        from .files import from_mapping
        return from_mapping(data, source)

    def to_toml(self) -> str:
        from .files import to_toml
        return to_toml(self)

    def save_toml(self, path) -> None:
        """Write the chair file whole (``-``: standard output); it loads back identically."""
        from .files import save_toml
        save_toml(self, path)

    # --- the thesis's chair ------------------------------------------------------------------------------
    @classmethod
    def from_parameters(cls, params: Parameters, name: str = "thesis") -> "Chair":
        """The thesis-shaped chair of a Parameters: castor f1 at (a_f1, b_f1) with share P_f, fixed wheels
        r1 at (0, +b_r1) and r2 at (0, -b_r1) of radius r_r with share (1 - P_f)/2 each."""
        castor = Castor("f1", **{f: getattr(params, Castor.THESIS_NAMES.get(f, f)) for f in CASTOR_ENTRIES
                                 if f not in Castor.NOT_IN_THESIS}, support=Share(params.P_f))
        rear = Share((1.0 - params.P_f) / 2)
        wheels = (FixedWheel("r1", 0.0, params.b_r1, params.r_r, support=rear),
                  FixedWheel("r2", 0.0, -params.b_r1, params.r_r, support=rear))
        parts = {part: cls_(**{f.name: getattr(params, f.name) for f in number_fields(cls_)
                               if f.name in THESIS_FIELDS})
                 for part, cls_ in _PART.items()}
        return cls(name, parts["body"], (castor,), wheels, "shares", parts["environment"], parts["use"])

    def thesis_shape_problem(self) -> str:
        """Why the chair is not thesis-shaped ('' when it is): shares mode, one castor, two fixed wheels at
        a = 0 mirrored (b = +b_r1 first) of one radius with equal shares, G not given, a level floor."""
        if self.inclined:
            return (f"it stands on an inclined floor (grade = {self.environment.grade!r} rad, cross_slope = "
                    f"{self.environment.cross_slope!r} rad; the thesis: level)")
        if self.load_mode != "shares":
            return f"it is in {self.load_mode} mode (the thesis: shares)"
        if len(self.castors) != 1:
            return f"it has {len(self.castors)} castors (the thesis: one)"
        if len(self.wheels) != 2:
            return f"it has {len(self.wheels)} fixed wheels (the thesis: two)"
        extra = [f"{k} = {getattr(self.castors[0], k)!r}" for k, v in Castor.NOT_IN_THESIS.items()
                 if getattr(self.castors[0], k) != v]
        if extra:
            return f"its castor has {', '.join(extra)} (the thesis: {Castor.NOT_IN_THESIS})"
        w1, w2 = self.wheels
        if not (w1.a == w2.a == 0.0 and w1.b > 0 and w2.b == -w1.b and w1.r == w2.r):
            return ("its fixed wheels are not the thesis's rear wheels (a = 0, b = +b_r1 then -b_r1, one "
                    "radius)")
        if w1.support.fraction != w2.support.fraction:
            return "its fixed wheels carry different shares (the thesis: (1 - P_f)/2 each)"
        return ""

    def to_parameters(self) -> Parameters:
        """The Parameters of a thesis-shaped chair (thesis_shape_problem() == ''); else refused."""
        problem = self.thesis_shape_problem()
        if problem:
            raise ChairError(f"chair {self.name} has no thesis Parameters: {problem}")
        castor, (w1, _) = self.castors[0], self.wheels
        values = {Castor.THESIS_NAMES.get(f, f): getattr(castor, f) for f in CASTOR_ENTRIES
                  if f not in Castor.NOT_IN_THESIS}
        values |= {n: getattr(part, n) for part in (self.body, self.environment, self.use)
                   for n in (f.name for f in number_fields(type(part))) if n in THESIS_FIELDS}
        values |= dict(b_r1=w1.b, r_r=w1.r, P_f=castor.support.fraction)
        return Parameters(**values)


def _shares_moment(chair: Chair, axis: str) -> float:
    """sum of share * a (axis "a") or share * b over every wheel: Eq. 8 generalised."""
    return float(sum(c.support.fraction * position(c)[0 if axis == "a" else 1] for c in chair.components))


def _fmt(x: float) -> str:
    return f"{x:.12g}"


def _check_chair(ch: Chair) -> None:
    """Every rule of docs/chairs.md ("Validation"), in that order."""
    check_chair_name(ch.name)
    for part, cls in (("body", Body), ("environment", Environment), ("use", Use)):
        if not isinstance(getattr(ch, part), cls):
            raise ChairError(f"chair {ch.name}: {part} = {getattr(ch, part)!r} is not a {cls.__name__}")
    if ch.load_mode not in LOAD_MODES:
        raise ChairError(f"load mode = {ch.load_mode!r} is unknown; allowed: {', '.join(LOAD_MODES)}")
    for kind, items, cls in (("castor", ch.castors, Castor), ("wheel", ch.wheels, FixedWheel)):
        for item in items:
            if not isinstance(item, cls):
                raise ChairError(f"chair {ch.name}: {kind} {item!r} is not a {cls.__name__}")
    if not ch.castors:
        raise ChairError(f"chair {ch.name} has no castor; allowed: at least one castor")
    if not ch.wheels:
        raise ChairError(f"chair {ch.name} has no fixed wheel; allowed: at least one (the fixed wheels' "
                         "axle carries the lateral no-slip constraint, the thesis's B)")
    seen = {}
    for c in ch.components:
        if c.name in seen:
            raise ChairError(f"chair {ch.name}: duplicate name {c.name!r} ({seen[c.name]} and "
                             f"{_kind(c)}); allowed: names unique over all castors and wheels")
        seen[c.name] = _kind(c)
    _check_supports(ch)
    _check_axle_and_footprint(ch)
    if ch.load_mode == "shares":
        _check_shares(ch)
    else:
        _check_springs(ch)


def check_chair_name(name) -> str:
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
        raise ChairError(f"chair name = {name!r} is not allowed: a letter, then letters, digits and _ "
                         "(it names the generated C, e.g. four_wheel_model.c)")
    return name


def _kind(c) -> str:
    return f"castor {c.name}" if isinstance(c, Castor) else f"wheel {c.name}"


def _check_supports(ch: Chair) -> None:
    allowed = {"shares": (Share,), "springs": (Spring, Rigid)}[ch.load_mode]
    for c in ch.components:
        if not isinstance(c.support, allowed):
            want = "load_share (Share)" if ch.load_mode == "shares" else "k, c, dz (Spring; k = inf: Rigid)"
            raise ChairError(f"chair {ch.name}: {_kind(c)} has support {type(c.support).__name__}, "
                             f"inconsistent with load mode {ch.load_mode!r}; allowed in {ch.load_mode} mode: "
                             f"{want} on every castor and wheel")


def _check_axle_and_footprint(ch: Chair) -> None:
    axle = ch.wheels[0].a
    for w in ch.wheels[1:]:
        if abs(w.a - axle) > TOLERANCE:
            raise ChairError(f"chair {ch.name}: {w.name}.a = {_fmt(w.a)} m is not on the axle of "
                             f"{ch.wheels[0].name} (a = {_fmt(axle)} m); allowed: every fixed wheel on one "
                             f"axle, a = {_fmt(axle)} m within {TOLERANCE:g} m")
    b_lo, b_hi = min(w.b for w in ch.wheels), max(w.b for w in ch.wheels)
    for c in ch.castors:
        if not (c.a_f > axle and b_lo <= c.b_f <= b_hi):
            raise ChairError(f"chair {ch.name}: castor {c.name} is mounted outside the chair at (a_f, b_f) "
                             f"= ({_fmt(c.a_f)}, {_fmt(c.b_f)}) m; allowed: {c.name}.a_f in "
                             f"({_fmt(axle)}, inf) (in front of the fixed wheels' axle) and {c.name}.b_f in "
                             f"[{_fmt(b_lo)}, {_fmt(b_hi)}] (between the outermost fixed wheels)")


def _check_shares(ch: Chair) -> None:
    total = sum(c.support.fraction for c in ch.components)
    if abs(total - 1.0) > TOLERANCE:
        listed = ", ".join(f"{c.name}.share = {_fmt(c.support.fraction)}" for c in ch.components)
        raise ChairError(f"chair {ch.name}: the load shares (load_share in a chair file) sum to {_fmt(total)} "
                         f"({listed}); allowed: 1 within {TOLERANCE:g}")
    for axis in ("a", "b"):
        given = getattr(ch.body, f"{axis}_G")
        derived = _shares_moment(ch, axis)
        if given is not None and abs(given - derived) > TOLERANCE:
            raise ChairError(f"chair {ch.name}: {axis}_G = {_fmt(given)} m disagrees with the load shares, "
                             f"which put G at {axis}_G = sum of share * {axis} = {_fmt(derived)} m (Eq. 8 "
                             f"generalised); allowed: {_fmt(derived)} within {TOLERANCE:g} m, or leave "
                             f"{axis}_G out")
    for n in ("h_G",):
        if getattr(ch.body, n) != 0.0:
            raise ChairError(f"chair {ch.name}: {n} = {_fmt(getattr(ch.body, n))} m acts only in springs "
                             "mode (shares mode is the thesis's planar model with constant loads); allowed "
                             "in shares mode: 0")


def _check_springs(ch: Chair) -> None:
    for n in ("a_G", "b_G"):
        if getattr(ch.body, n) is None:
            raise ChairError(f"chair {ch.name}: {n} is missing; springs mode needs the centre of mass "
                             "(a_G, b_G in m from B) to find the loads")
    rigid = [c for c in ch.components if isinstance(c.support, Rigid)]
    springs = [c for c in ch.components if isinstance(c.support, Spring)]
    names = lambda cs: ", ".join(c.name for c in cs)
    R = support_rows([contact_position(c) for c in rigid])          # where they hold the chair (statics.py)
    if len(rigid) > 3 or (rigid and np.linalg.matrix_rank(R, tol=1e-9) < len(rigid)):
        raise ChairError(f"chair {ch.name}: the rigid supports ({names(rigid)}) make the loads statically "
                         "indeterminate; allowed: at most three rigid supports, not on one line (two not "
                         "at one point), the others on springs (k finite)")
    J = support_rows([contact_position(c) for c in rigid + springs])
    if np.linalg.matrix_rank(J, tol=1e-9) < 3:
        raise ChairError(f"chair {ch.name}: the supports ({names(rigid + springs)}) do not hold the chair's "
                         "heave, pitch and roll (they lie on one line); allowed: at least three supports "
                         "not on one line")
    for name, load in rest_loads_of(ch).items():
        if load < 0:
            floor = ", or the floor's grade and cross_slope" if ch.inclined else ""
            raise ChairError(f"chair {ch.name}: {name} lifts off at rest (load {load:.6g} N in the chair's "
                             "equilibrium on its supports); allowed: every load >= 0 (change its dz or k, "
                             f"or a_G, b_G{floor})")


# used by changes.py and files.py
def as_float(name: str, value, unit: str) -> float:
    return as_number(name, value, unit, ChairError)


def suggest(name: str, known, listing: bool = True) -> str:
    """'; did you mean X, Y?' for the close matches of ``name`` in ``known``, else the list of ``known``
    (nothing with ``listing`` False)."""
    known = list(known)
    same_case = [n for n in known if n.lower() == name.lower()]
    hint = same_case + [n for n in difflib.get_close_matches(name, known, n=3) if n not in same_case]
    if hint:
        return f"; did you mean {', '.join(hint)}?"
    return f"; allowed: {', '.join(known)}" if listing else ""

