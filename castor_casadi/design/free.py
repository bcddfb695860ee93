"""What may be free in a design, the bounds of the free entries with their reasons, the push range, the
refusals of a degenerate fixed design and the initial designs of the multi-start.

Decision variables are entries of the chair's p (``NAME.PARAM``; `Chair.entry` resolves the plain names of
a one-castor chair, ``phi_x`` on the thesis chair): any castor's buildable geometry (phi_x, phi_y, sigma,
L_ex, L_ey, L_df, with the bounds design/bounds.py derives from the chair and their reasons), in springs mode a spring
castor's preload NAME.dz and stiffness NAME.k, and the push position b_P (the push block: between the
outermost fixed wheel, b_r1, plus a clearance and the bar's end).
"""
from __future__ import annotations

import math

import numpy as np

from ..chair import ChairError
from ..parameters import ParameterError, range_text
from .blocks.geometry import BOUND_REASONS, DEFAULT_BOUNDS
from .bounds import castor_bounds, push_lower
from .chairs import GEOMETRY, display

#: a spring castor's support (springs mode): preload dz and stiffness k, default bounds and why
SPRING_BOUNDS = {"dz": (0.0, 0.05), "k": (1.0e3, 1.0e6)}
SPRING_REASONS = {
    "dz": "preload: from none to 5 cm of compression, what a castor's coil spring and its adjuster take "
          "(designer's limit)",
    "k": "stiffness: from a soft 1 kN/m coil to 1 MN/m, about a rigid fork and tyre (designer's limit)",
}


def where(chair, source: str = "") -> str:
    return f"chair {chair.name}" + (f" ({source})" if source and source != chair.name else "")


def allowed(chair) -> tuple:
    """The p entries of ``chair`` that may be decision variables (and b_P, the push position)."""
    out = tuple(f"{c.name}.{g}" for c in chair.castors for g in GEOMETRY)
    out += tuple(f"{c.name}.{s}" for c in chair.castors if c.support.kind == "spring" for s in SPRING_BOUNDS)
    return out + ("b_P",)


def shown(chair, entries) -> str:
    return ", ".join(display(chair, e) for e in entries)


def resolve(chair, names, source: str = "", option: str = "--free") -> tuple:
    """(entries, {entry: the name as given}) of the free names (a list or "a,b,c"), each checked to be a
    decision variable; a refused name raises ChairError naming the chair, the option, the value and the
    allowed names."""
    names = [n.strip() for n in names.split(",") if n.strip()] if isinstance(names, str) else list(names)
    ok = allowed(chair)
    out, given = [], {}
    for name in names:
        try:
            entry = "b_P" if name == "b_P" else chair.entry(name)
        except ChairError as exc:
            raise ChairError(f"{where(chair, source)}: {option} {name}: free variable {name!r} is unknown: {exc}; "
                             f"allowed: {shown(chair, ok)}") from None
        if entry not in ok:
            text = name if name == entry else f"{name} ({entry})"
            raise ChairError(f"{where(chair, source)}: {option} {text} cannot be a decision variable; allowed: "
                             f"{shown(chair, ok)}")
        if entry in out:
            raise ChairError(f"{where(chair, source)}: {option} {name}: {entry} is given twice")
        out.append(entry)
        given[entry] = name
    return tuple(out), given


def _meta(chair, entry):
    from ..chair.changes import component_params
    from ..parameters import metadata
    owner, dot, param = entry.partition(".")
    return component_params(chair.component(owner))[param] if dot else metadata(entry)


def box(chair, free, bounds: dict | None, source: str = "", rules: str = "chair") -> tuple:
    """(entry -> (lo, hi), entry -> reason) of the free design entries (not b_P: `push_range`); ``bounds``
    (names as for `resolve`) override the defaults. A bound that is not finite, lower > upper, outside the
    parameter's admissible range, or of an entry that is not free is refused; so are bounds of L_ex that
    include L_ex <= 0 (no trail), rather than clipped. ``rules``: "chair" (design/bounds.py, derived from the
    chair) or "fixed" (the one table of docs/optimiser.md before the chair-derived rules, today's main job)."""
    given = {}
    for name, pair in (bounds or {}).items():
        if name == "b_P":
            continue
        try:
            entry = chair.entry(name)
        except ChairError as exc:
            raise ChairError(f"{where(chair, source)}: --bound {name}: bounds given for {name!r}: {exc}; allowed: "
                             f"{shown(chair, free)}") from None
        if entry not in free:
            raise ChairError(f"{where(chair, source)}: --bound {name}: bounds given for {name!r}, which is not "
                             f"free; allowed: {shown(chair, tuple(free) + ('b_P',))}")
        given[entry] = pair
    out, reasons = {}, {}
    for entry in free:
        param = entry.rpartition(".")[2]
        if param in SPRING_BOUNDS:
            default, reason = SPRING_BOUNDS[param], SPRING_REASONS[param]
        elif rules == "fixed":
            default, reason = DEFAULT_BOUNDS[param], BOUND_REASONS[param]
        else:
            lo_, hi_, reason = castor_bounds(chair, entry.partition(".")[0])[param]
            default = (lo_, hi_)
        lo, hi = given.get(entry, default)
        if entry in given:
            reason = "a bound set by the request (--bound)"
        m, name = _meta(chair, entry), display(chair, entry)
        unit = m["unit"]
        head = f"{where(chair, source)}: --bound {name}: bounds"
        for v in (lo, hi):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise ChairError(f"{head}: bound {v!r} of {name} is not a finite number ({unit})")
        if lo > hi:
            raise ChairError(f"{head} of {name}: lower {lo!r} {unit} > upper {hi!r} {unit}")
        ok_lo = lo > m["lo"] if m["lo_open"] else lo >= m["lo"]
        ok_hi = hi < m["hi"] if m["hi_open"] else hi <= m["hi"]
        if not (ok_lo and ok_hi):
            raise ChairError(f"{head} [{lo!r}, {hi!r}] {unit} of {name} leave the admissible range "
                             f"{range_text(m)} {unit} ({m['doc']}): no design there exists")
        if param == "L_ex" and lo <= 0:
            raise ChairError(f"{head} [{lo!r}, {hi!r}] m of {name} include L_ex <= 0, where the castor has no trail "
                             "(the steady state is singular at L_ex = 0 and there is no trailing branch below); "
                             "allowed: 0 < lower <= upper, e.g. [0.01, 0.15] m")
        out[entry], reasons[entry] = (float(lo), float(hi)), reason
    return out, reasons


def _finite(name, v, unit):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
        raise ParameterError(f"{name} = {v!r} {unit}; allowed: a finite number >= 0")
    return float(v)


def wheel_b(chair) -> float:
    """b of the outermost fixed wheel on the right (the thesis's b_r1): where the push bar starts."""
    return float(max(w.b for w in chair.wheels))


def push_range(chair, bounds, bar_length: float, clearance: float, tyre_width: float = 0.0) -> tuple:
    """(lo, hi) of a free push position: b_r1 + the tyre's half width + clearance (design/bounds.py) to the
    bar's end, or ``bounds["b_P"]``."""
    for name, v in (("clearance", clearance), ("bar_length", bar_length), ("tyre_width", tyre_width)):
        if _finite(name, v, "m") < 0:
            raise ParameterError(f"{name} = {v!r} m; allowed: a finite number >= 0")
    b_r1 = wheel_b(chair)
    lo, hi = push_lower(chair, clearance, tyre_width)[0], float(bar_length)
    if bounds and "b_P" in bounds:
        lo, hi = (float(v) for v in bounds["b_P"])
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise ParameterError(f"bounds of b_P: [{lo!r}, {hi!r}] m (--bound b_P); allowed: finite lower <= upper")
    elif hi < lo:
        least = (f"b_r1 = {b_r1!r} m" if clearance == 0 and tyre_width == 0 else f"b_r1 + clearance = {lo!r} m"
                 if tyre_width == 0 else f"b_r1 + tyre half width + clearance = {lo!r} m")
        raise ParameterError(f"bar_length = {hi!r} m is shorter than {least}: no push location b_r1 + clearance "
                             f"<= b_P <= bar_length exists; allowed: bar_length >= {lo!r}")
    if lo < b_r1:
        raise ParameterError(f"bounds of b_P: lower {lo!r} m < b_r1 = {b_r1!r} m (the rear wheel, the outermost "
                             f"fixed wheel's b); allowed: lower >= b_r1")
    return lo, hi


def positive_or_none(name, value, unit):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} = {value!r} {unit}; allowed: a positive finite number (or None)")
    return float(value)


def _spread(lo, hi, u):
    """The point u in (0, 1) of [lo, hi]: geometric where the bounds are positive and two decades or more
    apart (a stiffness), else linear."""
    if lo > 0 and hi >= 100 * lo:
        return float(lo * (hi / lo) ** u)
    return float(lo + (hi - lo) * u)


def initial_designs(chair, entries, given, box, starts, seed) -> list:
    """The initial designs (entry -> value) of the multi-start: the chair itself clipped into the bounds,
    then starts - 1 seeded designs in the middle 80 % of the box; or the given list of designs (names as
    the user wrote them), the missing entries from the chair."""
    values = chair.values()
    if isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        if starts < 1:
            raise ParameterError(f"starts = {starts!r}; allowed: an integer >= 1 or a list of designs")
        out = [{e: float(np.clip(values[e], *box[e])) for e in entries}]
        rng = np.random.default_rng(seed)
        for _ in range(starts - 1):
            out.append({e: _spread(*box[e], 0.1 + 0.8 * rng.random()) for e in entries})
        return out
    if isinstance(starts, bool) or not isinstance(starts, (list, tuple)):
        raise ParameterError(f"starts = {starts!r}; allowed: an integer >= 1 or a list of designs")
    by_name = {given.get(e, e): e for e in entries} | {e: e for e in entries}
    out = []
    for init in starts:
        for n in init:
            if n not in by_name:
                raise ParameterError(f"start {init}: {n!r} is not a free design variable "
                                     f"({', '.join(given.get(e, e) for e in entries)})")
        design = {by_name[n]: v for n, v in init.items()}
        out.append({e: float(np.clip(design.get(e, values[e]), *box[e])) for e in entries})
    if not out:
        raise ParameterError("starts is an empty list; give at least one initial design")
    return out


def check_fixed_geometry(chair, entries, min_trail):
    """Refuse a fixed design that is degenerate before any solve: a castor with a fixed L_ex <= 0 (no
    trail: the lateral force drops out of the swivel balance and the trailing branch, theta_dot L_ex > 0,
    does not exist), or a castor none of whose geometry is free with a normal trail below min_trail."""
    for c in chair.castors:
        name = display(chair, f"{c.name}.L_ex")
        if f"{c.name}.L_ex" not in entries and not c.L_ex > 0:
            raise ParameterError(f"{name} = {c.L_ex!r} m is fixed (not a decision variable) and leaves the "
                                 "castor without a trail: the steady state is singular at L_ex = 0 and has no "
                                 f"trailing branch for L_ex < 0; allowed: {name} in (0, inf) m, or make it free")
    for c in chair.castors:
        if any(e.startswith(c.name + ".") for e in entries):
            continue
        from .chairs import castor_parameters
        from .statics import normal_trail         # CasADi model: only when it is needed
        delta_c = 0.0 if chair.use.v_wc > 0 else math.pi
        T_n = normal_trail(castor_parameters(chair, c.name), delta_c)
        if not T_n >= min_trail:
            label = "" if len(chair.castors) == 1 else f"castor {c.name}: "
            raise ParameterError(f"{label}the fixed design's normal trail T_n = {T_n:.6g} m (moment arm of F_t "
                                 f"about the swivel axis at delta = {delta_c:g} rad; L_ex = {c.L_ex!r} m, "
                                 f"phi_y = {c.phi_y!r} rad) is below min_trail = {min_trail:g} m: the steady "
                                 "state is singular at T_n = 0 and the castor leads for T_n < 0; "
                                 f"allowed: T_n >= {min_trail:g} m")
