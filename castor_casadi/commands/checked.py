"""Every option of every command checked up front (issue 24): argparse types from one table, OPTIONS.

`harden(parser, command)` gives each option of a command's parser its check before anything runs:

- a float or integer option: ASCII digits (`castor_casadi.limits.number`, ``١`` is not 1), then the range
  of its `Real` or `Count` in OPTIONS (NaN and infinity are outside every range);
- a list or range of numbers (``K1,K2,...``, ``START:STOP:N``, ``LO:HI``; `Numbers`): ASCII, finite,
  within its magnitude, LO < HI, and at most its number of points, counted before any array is built
  (``--curvatures=0:1:100000000`` is refused, not allocated);
- every other text option: not empty (``--free ''`` or ``--surfaces ''`` is an empty list, not "the
  defaults").

The few options whose command checks their range itself (`OWN_CHECK`: the messages their tests know)
get the ASCII check only. A refusal is one line ``castor-casadi CMD: error: --OPTION = VALUE: allowed
RANGE`` and exit status 2, raised once the command line is parsed (`raise_refused`), before the command
runs.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

from ..limits import KAPPA_MAX, MAX_SCENARIOS, MAX_SOLVES, R_TURN_MIN, integer, number
from ..parameters import ParameterError

INF = math.inf
#: floor surfaces a design NLP can have a scenario on (hard, carpet)
N_FLOORS = 2
#: occupant load fractions of the main job's robust scenario set (design.main_job.N_P_F)
N_P_F = 5


@dataclass(frozen=True)
class Real:
    """A float option in [lo, hi] (open ends where said); ``min_abs``: |x| at least that (and not 0)."""
    unit: str
    lo: float = -INF
    hi: float = INF
    lo_open: bool = False
    hi_open: bool = False
    min_abs: float = 0.0
    why: str = ""

    def allowed(self) -> str:
        if self.min_abs:
            return f"finite with |x| >= {self.min_abs:g} {self.unit}"
        if self.lo == 0 and self.lo_open and self.hi == INF:
            return "a finite number > 0"
        left = "(" if self.lo_open or self.lo == -INF else "["
        right = ")" if self.hi_open or self.hi == INF else "]"
        return f"{left}{_g(self.lo)}, {_g(self.hi)}{right} {self.unit}".rstrip()

    def check(self, option: str, text: str) -> float:
        value = number(text, option, self.unit)
        ok = math.isfinite(value) and (value > self.lo if self.lo_open else value >= self.lo) \
            and (value < self.hi if self.hi_open else value <= self.hi) and abs(value) >= self.min_abs \
            and (value != 0 or not self.min_abs)
        if not ok:
            raise ParameterError(f"{option} = {value!r} {self.unit}: allowed {self.allowed()}"
                                 + (f" ({self.why})" if self.why else ""))
        return value


@dataclass(frozen=True)
class Count:
    """An integer option in [lo, hi]."""
    lo: int
    hi: int
    why: str = ""

    def check(self, option: str, text: str) -> int:
        value = integer(text, option)
        if not self.lo <= value <= self.hi:
            raise ParameterError(f"{option} = {value}: allowed {self.lo} to {self.hi}"
                                 + (f" ({self.why})" if self.why else ""))
        return value


@dataclass(frozen=True)
class Numbers:
    """Text that the command parses as numbers: ``forms`` of "list" (V1,V2,...), "range" (START:STOP:N)
    and "pair" (LO:HI; ``NAME=LO:HI`` with ``named``), each value finite and within [lo, hi], at most
    ``max_points`` of them; the text is returned unchanged."""
    unit: str
    forms: tuple = ("list", "range")
    lo: float = -INF
    hi: float = INF
    max_points: int = 10 ** 6
    why: str = "one run"
    named: bool = False

    def check(self, option: str, text: str) -> str:
        body = text.partition("=")[2] if self.named else text
        shown = f"{option} {text!r}"
        if self.named and "=" not in text:
            return text                              # the command names the missing NAME=
        parts = body.split(":")
        if len(parts) == 3 and "range" in self.forms:
            start, stop = (number(x, shown, self.unit) for x in parts[:2])
            n = integer(parts[2], f"{shown}: N")
            self._values(shown, (start, stop))
            if n > self.max_points:
                raise ParameterError(f"{shown}: N = {n} points is more than the {self.max_points} {self.why}; "
                                     "split the range into several runs")
            if n < 1:
                raise ParameterError(f"{shown}: N = {n} points; allowed: 1 to {self.max_points}")
        elif len(parts) == 2 and "pair" in self.forms:
            lo, hi = (number(x, shown, self.unit) for x in parts)
            self._values(shown, (lo, hi))
            if not lo < hi:
                raise ParameterError(f"{shown}: LO = {lo!r} >= HI = {hi!r}; allowed: LO < HI ({self.unit})")
        elif len(parts) == 1 and "list" in self.forms:
            items = body.split(",")
            if len(items) > self.max_points:
                raise ParameterError(f"{shown}: {len(items)} values is more than the {self.max_points} "
                                     f"{self.why}")
            self._values(shown, [number(x, shown, self.unit) for x in items])
        else:
            forms = {"list": "V1,V2,...", "range": "START:STOP:N", "pair": "LO:HI"}
            raise ParameterError(f"{shown}: expected {' or '.join(forms[f] for f in self.forms)} "
                                 f"({self.unit})")
        return text

    def _values(self, shown: str, values) -> None:
        for v in values:
            if not (math.isfinite(v) and self.lo <= v <= self.hi):
                raise ParameterError(f"{shown}: {v!r} {self.unit} is outside [{_g(self.lo)}, {_g(self.hi)}] "
                                     f"{self.unit} (finite)")


def _g(x: float) -> str:
    return "inf" if x == INF else "-inf" if x == -INF else f"{x:g}"


CURVATURES = dict(unit="1/m", lo=-KAPPA_MAX, hi=KAPPA_MAX)
#: (command or None for every command, option) -> its check
OPTIONS = {
    # simulate (the messages of commands/simulate.check_times, which also checks t_end / dt_out)
    ("simulate", "--t-end"): Real("s", 0, INF, lo_open=True),
    ("simulate", "--dt-out"): Real("s", 0, INF, lo_open=True),
    ("simulate", "--delta-dot-tol"): Real("rad/s", 0, INF, lo_open=True),
    ("simulate", "--settle-tol"): Real("m/s", 0, INF, lo_open=True),
    # steady, static, stability
    ("steady", "--r-turn"): Real("m", min_abs=R_TURN_MIN, why=f"|1/r_turn| <= {KAPPA_MAX:g} 1/m; --curvature 0 "
                                                               "for a straight line"),
    ("steady", "--curvature"): Numbers(**CURVATURES, why="one run solves"),
    ("steady", "--threads"): Count(1, 1024, "cores for a sweep"),
    ("static", "--curvature"): Real("1/m", -KAPPA_MAX, KAPPA_MAX),
    ("stability", "--curvature"): Real("1/m", -KAPPA_MAX, KAPPA_MAX),
    # optimise: sizes (scenarios: memory; starts and Pareto points: IPOPT solves)
    ("optimise", "--band-points"): Count(2, MAX_SCENARIOS // N_FLOORS,
                                         f"each adds a scenario on each floor to the NLP, about 1.7 MB each: at most "
                                         f"{MAX_SCENARIOS} scenarios"),
    ("optimise", "--curvatures"): Numbers(**CURVATURES, max_points=MAX_SCENARIOS // N_FLOORS,
                                          why=f"scenarios per floor of one NLP (at most {MAX_SCENARIOS} scenarios, "
                                              "about 1.7 MB of memory each)"),
    ("optimise", "--speeds"): Numbers("m/s", ("list",), -100.0, 100.0, MAX_SCENARIOS // (N_FLOORS * N_P_F),
                                      why=f"speeds of the robust scenario set (each adds {N_FLOORS * N_P_F} "
                                          f"scenarios; at most {MAX_SCENARIOS})"),
    ("optimise", "--starts"): Count(1, MAX_SOLVES, "each start is one more IPOPT solve"),
    ("optimise", "--pareto-points"): Count(0, MAX_SOLVES, "each point is one more IPOPT solve"),
    ("optimise", "--max-iter"): Count(1, 100_000, "IPOPT's iteration limit"),
    # optimise: the problem's numbers
    ("optimise", "--curvature-band"): Numbers(forms=("pair",), **CURVATURES),
    ("optimise", "--P-f-range"): Numbers("-", ("pair",), 0.0, 1.0),
    ("optimise", "--preferred-sector"): Numbers("rad", ("pair",), -2 * math.pi, 2 * math.pi),
    ("optimise", "--bound"): Numbers("SI units", ("pair",), -1e6, 1e6, named=True),
    ("optimise", "--bar-length"): Real("m", 0, 100.0, lo_open=True),
    ("optimise", "--turning-cap"): Real("-", 0, 1000.0, lo_open=True, why="times the reference chair's"),
    ("optimise", "--clearance"): Real("m", -1.0, 10.0),
    ("optimise", "--wheel-clearance"): Real("m", -1.0, 1.0),
    ("optimise", "--max-barrier"): Real("J", 0, 1e4, lo_open=True),
    ("optimise", "--regularisation"): Real("N^2 m^2/rad^2", 0, 1e6),
    ("optimise", "--max-F-t"): Real("N", 0, 1e6, lo_open=True),
    ("optimise", "--max-F-P"): Real("N", 0, 1e6, lo_open=True),
    ("optimise", "--max-dz-D"): Real("m", 0, 1.0, lo_open=True),
    ("optimise", "--min-trail"): Real("m", 0, 1.0),
    # others
    ("study", "--workers"): Count(0, 64, "figure processes; 0: none"),
    ("bench", "--repeat"): Count(1, 1000),
    ("explore", "--port"): Count(1, 65535, "a local TCP port"),
}
#: options whose command checks the range itself (with messages its tests know): ASCII only here
OWN_CHECK = {("stability", "--speed"), ("stability", "--speeds"), ("stability", "--trails"),
             ("stability", "--mass-scales"), ("bicycle", "--speeds")}


def spec(command: str, option: str):
    return OPTIONS.get((command, option)) or OPTIONS.get((None, option))


class Refused(str):
    """The value of an option its check refused: the message (raised by `raise_refused` once the command
    line is parsed, so that the refusal is the command's one-line error with exit status 2, as every
    other refused value, and not argparse's SystemExit)."""


def raise_refused(args) -> None:
    """Raise the first refusal among the parsed options (`ParameterError`), if any."""
    for value in vars(args).values():
        for item in value if isinstance(value, list) else [value]:
            if isinstance(item, Refused):
                raise ParameterError(str(item))


def _typed(check, option: str):
    def convert(text: str):
        try:
            return check(option, text)
        except ParameterError as exc:
            return Refused(str(exc))
    convert.__name__ = getattr(check, "__name__", "value")
    return convert


def _nonempty(option: str, text: str) -> str:
    if not text.replace(",", "").strip():
        raise ParameterError(f"{option} {text!r}: empty; allowed: a value (a name, a list of names or a file name; "
                             "see --help)")
    return text


def _ascii_float(option: str, text: str) -> float:
    return number(text, option)


def _ascii_int(option: str, text: str) -> int:
    return integer(text, option)


def harden(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    """Give every option of ``command``'s parser its check (see the module's docstring)."""
    for action in parser._actions:
        if not action.option_strings or action.nargs == 0:
            continue
        option = max(action.option_strings, key=len)
        s = spec(command, option)
        if (command, option) in OWN_CHECK:
            s = None
        if action.type is float:
            action.type = _typed(s.check if s else _ascii_float, option)
        elif action.type is int:
            action.type = _typed(s.check if s else _ascii_int, option)
        elif action.type is None and not action.choices:
            if isinstance(s, (Real, Count)):         # an option parsed later (the design registry's rows)
                action.type = _typed(s.check, option)
            elif isinstance(s, Numbers):
                check = s.check
                action.type = _typed(lambda o, t, check=check: check(o, _nonempty(o, t)), option)
            else:
                action.type = _typed(_nonempty, option)
    return parser
