"""The limits of what the package reads: input files, numbers, sizes and the model's parameters (issue 24).

Everything here refuses with one line that names the file or parameter, the value and the allowed range
(`ParameterError`, a ValueError: the command line's exit status 2), before any work is done:

- **input files** (a chair or design file, `read_toml`): a regular file (not a FIFO, which would block,
  nor a device such as ``/dev/zero``, which never ends; opened without blocking and checked on the open
  descriptor), at most MAX_FILE_BYTES, UTF-8, not empty; TOML nested at most MAX_DEPTH deep, integers
  within +-MAX_INTEGER (exact in a double: a 400-digit integer would overflow the float it becomes);
- **numbers on the command line** (`number`, `integer`): ASCII digits only (Python's float() reads
  ``١`` (Arabic-Indic one) as 1.0), no underscores;
- **the model's range** (`check_model`, applied where input enters: every chair and design file, and
  the design of every command after ``--set``; Parameters and chair components themselves keep the
  mathematical ranges that the generated C's castor_p_check applies too): beyond MODEL_LIMITS a
  parameter makes the chair model meaningless or its arithmetic overflow (a mass of 1e308 kg, a turn
  radius of 1e-320 m whose curvature is infinite, a spring of 1e-300 N/m that carries nothing or of 1e308
  N/m whose stiffness matrix is singular). The limits are generous: a hundred times anything a wheelchair
  has;
- **sizes** tied to memory: a design NLP costs about SCENARIO_BYTES per scenario (measured on the
  development machine with /usr/bin/time's maximum resident set size: the main job's band of 33, 65 and
  129 curvatures on two floors 172, 280 and 495 MB, i.e. 3.4 MB per band point or 1.7 MB per scenario;
  `--objective free_moment` with 10, 40 and 160 curvatures 93, 182 and 551 MB, 1.5 MB per scenario), so
  MAX_SCENARIOS scenarios stay within MEMORY_BUDGET; every start or Pareto point is one more IPOPT solve
  (about 0.1 s of the main job), so MAX_SOLVES bounds them in time.
"""
from __future__ import annotations

import math
import os
import re
import stat

import numpy as np

from .parameters import ParameterError

#: the memory one run may take (bytes); the sizes below keep a run within it
MEMORY_BUDGET = 2 * 2 ** 30
#: memory per scenario of a design NLP (bytes; measured, see the module's docstring)
SCENARIO_BYTES = 1.7e6
#: scenarios of one design NLP (1000 x 1.7 MB = 1.7 GB, with the process's 0.1 GB within MEMORY_BUDGET)
MAX_SCENARIOS = 1000
#: starts of a multi-start, points of a Pareto front: IPOPT solves of one run (about 0.1 s each)
MAX_SOLVES = 1000
#: a chair or design file (bytes): the built-in chairs' files are about 2 kB
MAX_FILE_BYTES = 4 * 2 ** 20
#: nesting of tables and arrays in a TOML file (a chair file needs 3)
MAX_DEPTH = 16
#: integers in a TOML file: exact in a double
MAX_INTEGER = 2 ** 53
#: castors and fixed wheels of one chair (its symbolic model and compiled C grow with each)
MAX_WHEELS = 16

#: the model's range of a parameter by unit: (smallest magnitude of a parameter that must be positive,
#: largest magnitude of any); see `model_refusal`
MODEL_LIMITS = {
    "m": (1e-6, 100.0),                  # lengths: a chair is about 1 m; a turn radius has its own limit
    "kg": (1e-6, 1e5),
    "kg m^2": (1e-9, 1e5),
    "m/s": (1e-6, 100.0),
    "m/s^2": (1e-3, 1e3),
    "-": (1e-9, 100.0),                  # friction and rolling resistance coefficients; shares lie in [0, 1]
    "N": (1e-6, 1e6),
    "N m": (1e-6, 1e6),
    "N/m": (1.0, 1e10),                  # a spring's stiffness (k = inf: rigid)
    "N s/m": (1e-6, 1e7),
    "N m s/rad": (1e-9, 1e4),
    "1/m": (1e-9, 1e3),                  # curvatures
}
#: the largest curvature 1/r_turn of the model (1/m): a turn about a point 1 mm from B
KAPPA_MAX = MODEL_LIMITS["1/m"][1]
#: the smallest turn radius |r_turn| (m)
R_TURN_MIN = 1.0 / KAPPA_MAX

_NUMBER = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)\Z", re.IGNORECASE)
_INTEGER = re.compile(r"[+-]?[0-9]+\Z")


def _fmt(x: float) -> str:
    return "inf" if x == math.inf else "-inf" if x == -math.inf else f"{x:g}"


def model_refusal(name: str, value: float, m: dict) -> str | None:
    """Why ``value`` (finite) makes the model meaningless, or None (also when it is outside the range of
    the metadata ``m``: `parameters.check_value` refuses it so):
    its magnitude is above the largest of its unit in MODEL_LIMITS, or it must be positive (its range
    starts at 0) and is below the smallest; a turn radius must be at least R_TURN_MIN in magnitude."""
    base = name.rpartition(".")[2]
    unit = m.get("unit")
    if not math.isfinite(value):
        return None                                     # NaN: refused by check_value; inf: "absent" where allowed
    inside = (value > m["lo"] if m["lo_open"] else value >= m["lo"]) and \
        (value < m["hi"] if m["hi_open"] else value <= m["hi"])
    if not inside:
        return None                                     # refused by its own range (check_value says so)
    if base == "r_turn":
        if value != 0 and abs(value) < R_TURN_MIN:          # (0 has its own refusal: "not allowed")
            return (f"{name} = {value!r} m is outside the model's range |r_turn| >= {R_TURN_MIN:g} m (its "
                    f"curvature 1/r_turn would exceed {KAPPA_MAX:g} 1/m)")
        return None
    if unit not in MODEL_LIMITS:
        return None
    smallest, largest = MODEL_LIMITS[unit]
    lo, hi = max(m["lo"], -largest), min(m["hi"], largest)
    positive = m["lo"] == 0 and m["lo_open"]
    if positive:
        lo = smallest
    if lo <= value <= hi:
        return None
    left = "[" if positive or lo > m["lo"] or not m["lo_open"] else "("
    right = "]" if hi < m["hi"] or not m["hi_open"] else ")"
    return (f"{name} = {value!r} {unit} is outside the model's range {left}{_fmt(lo)}, {_fmt(hi)}{right} {unit} "
            f"(beyond it the chair model means nothing; {m.get('doc', '')})").replace("; )", ")")


def check_model(design, source: str = "", error=ParameterError):
    """``design`` (Parameters or a Chair) unless a parameter is beyond the model's range
    (`model_refusal`; the message names it as --set does: ``m_wc``, ``f1.k``, prefixed by ``source``)."""
    for name, value, meta in _numbers(design):
        reason = model_refusal(name, value, meta) if value is not None and math.isfinite(value) else None
        if reason:
            raise error(f"{source}: {reason}" if source else reason)
    return design


def check_changes(design, changes: dict, error=ParameterError) -> dict:
    """``changes`` (NAME: value, as --set gives them) unless a value is beyond the model's range of the
    parameter it sets; checked before the design is built (a chair's statics solve at construction).
    Unknown names are left to the design's ``with_``, which names them."""
    metas = {n: m for n, _, m in _numbers(design)}
    for name, value in changes.items():
        key = name
        if key not in metas and hasattr(design, "entry"):
            try:
                key = design.entry(name)
            except ValueError:
                continue
        meta = metas.get(key)
        if meta is not None and isinstance(value, (int, float)) and math.isfinite(value):
            reason = model_refusal(name, float(value), meta)
            if reason:
                raise error(reason)
    return changes


def _numbers(design):
    """(name, value, metadata) of every number of a design: Parameters' fields, or a chair's parts,
    castors, wheels and their supports (named NAME.PARAM, as in p_layout)."""
    import dataclasses
    if dataclasses.is_dataclass(design) and not hasattr(design, "castors"):
        for f in dataclasses.fields(design):
            if "unit" in f.metadata:
                yield f.name, getattr(design, f.name), f.metadata
        return
    for part in (design.body, design.environment, design.use):
        yield from _fields(part, "")
    for c in design.components:
        yield from _fields(c, f"{c.name}.")
        support = c.support
        for entry, field_name in getattr(support, "ENTRIES", {}).items():
            meta = next(f.metadata for f in dataclasses.fields(support) if f.name == field_name)
            yield f"{c.name}.{entry}", getattr(support, field_name), meta


def _fields(obj, prefix: str):
    import dataclasses
    for f in dataclasses.fields(obj):
        if "unit" in f.metadata:
            yield prefix + f.name, getattr(obj, f.name), f.metadata


def number(text: str, what: str, unit: str = "") -> float:
    """``text`` as a float: ASCII digits, an optional sign, point and exponent, or inf/nan (refused by the
    range checks that follow, which name them); anything else (``١``, ``1_000``, ``0x10``) is refused."""
    t = text.strip()
    if not _NUMBER.match(t):
        units = f" in {unit}" if unit else ""
        raise ParameterError(f"{what} {text!r}: not a number; allowed: a decimal number{units} in ASCII digits "
                             "(e.g. 0.1, -2, 1e-3)")
    return float(t)


def integer(text: str, what: str) -> int:
    """``text`` as an int of ASCII digits (an optional sign)."""
    t = text.strip()
    if not _INTEGER.match(t):
        raise ParameterError(f"{what} {text!r}: not a whole number; allowed: ASCII digits, e.g. 3")
    return int(t)


# --- input files -------------------------------------------------------------------------------------------
_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def split_assignment(item: str, option: str, form: str, example: str) -> tuple[str, str]:
    """``NAME=TEXT`` of a repeatable option (--set, --bound) as (NAME, TEXT)."""
    name, sep, text = item.partition("=")
    if not sep:
        raise ParameterError(f"{option} {item!r}: expected {form}, e.g. {option} {example}")
    return name.strip(), text


def parse_curvatures(text: str, option: str = "--curvature", max_points: int | None = None,
                     max_abs: float = KAPPA_MAX) -> np.ndarray:
    """Curvatures 1/r_turn in 1/m: ``K``, ``K1,K2,...`` or ``START:STOP:N`` (N >= 1), in ASCII digits,
    all finite and at most ``max_abs`` in magnitude (the model's curvature limit by default); at most
    ``max_points`` of them (checked before any array is built)."""
    parts = text.split(":")
    try:
        if len(parts) == 3:
            start, stop, n = number(parts[0], option), number(parts[1], option), integer(parts[2], option)
            if max_points is not None and n > max_points:
                raise ParameterError(f"{option} {text!r}: N = {n} points is more than the {max_points} "
                                     "one run solves; split the range into several runs")
            if n >= 1 and all(math.isfinite(v) and abs(v) <= max_abs for v in (start, stop)):
                return np.linspace(start, stop, n)
        elif len(parts) == 1:
            values = np.array([number(v, option) for v in text.split(",")])
            if values.size and np.all(np.isfinite(values)) and np.all(np.abs(values) <= max_abs):
                return values
    except ParameterError as exc:
        if "points is more than" in str(exc):
            raise
    raise ParameterError(f"{option} {text!r}: expected K, K1,K2,... or START:STOP:N (N >= 1), in 1/m, each "
                         f"finite within [-{max_abs:g}, {max_abs:g}] 1/m (ASCII digits)")


def read_input(path, what: str = "a chair or design file") -> str:
    """The text of an input file, read whole through one descriptor: opened without blocking (a FIFO
    would wait for a writer) and refused unless it is a regular file of at most MAX_FILE_BYTES, UTF-8
    and not empty. OSErrors (missing, a folder, no permission) name the path."""
    import errno
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except IsADirectoryError:
        raise IsADirectoryError(errno.EISDIR, "Is a directory", path) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(errno.EISDIR, "Is a directory", path)
        if not stat.S_ISREG(st.st_mode):
            kind = next((k for test, k in _KINDS if test(st.st_mode)), "not a regular file")
            raise ParameterError(f"{path}: is {kind}; allowed: a regular file ({what})")
        if st.st_size > MAX_FILE_BYTES:
            raise ParameterError(f"{path}: {st.st_size} bytes; allowed: at most {MAX_FILE_BYTES} bytes "
                                 f"({MAX_FILE_BYTES // 2 ** 20} MiB) for {what}")
        chunks, size = [], 0
        while size <= MAX_FILE_BYTES:
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > MAX_FILE_BYTES:                           # grew while read
            raise ParameterError(f"{path}: more than {MAX_FILE_BYTES} bytes; allowed: at most "
                                 f"{MAX_FILE_BYTES // 2 ** 20} MiB for {what}")
    except OSError as exc:
        if exc.filename is None:
            raise type(exc)(exc.errno, exc.strerror, path) from None
        raise
    finally:
        os.close(fd)
    try:
        text = b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError:
        raise ParameterError(f"{path}: not a text file (TOML is UTF-8 text)") from None
    if not text.strip():
        raise ParameterError(f"{path}: is empty; allowed: {what} with at least one parameter "
                             "(docs/chairs.md)")
    return text


def read_toml(path, what: str = "a chair or design file") -> dict:
    """The parsed TOML of an input file (`read_input`), refused when it is not valid TOML, nests deeper
    than MAX_DEPTH, holds an integer beyond +-MAX_INTEGER, or has no key at all (only comments)."""
    import tomllib
    text = read_input(path, what)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError(f"{path}: tables or arrays nested too deep to read; allowed: at most "
                             f"{MAX_DEPTH} levels") from None
    _check_tree(data, os.fspath(path), (), 1)
    if not data:
        raise ParameterError(f"{path}: has no parameters (only comments); allowed: {what} with at least one "
                             "parameter (docs/chairs.md)")
    return data


def _check_tree(value, path: str, keys: tuple, depth: int) -> None:
    """Depth and integer magnitudes, iteratively over the parsed TOML."""
    stack = [(value, keys, depth)]
    while stack:
        value, keys, depth = stack.pop()
        where = ".".join(str(k) for k in keys) or "the top level"
        if isinstance(value, (dict, list)):
            if depth > MAX_DEPTH:
                raise ParameterError(f"{path}: {where} is nested {depth} levels deep; allowed: at most {MAX_DEPTH}")
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend((v, (*keys, k), depth + 1) for k, v in items)
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_INTEGER:
            digits = len(str(abs(value))) if value.bit_length() < 14000 else "thousands of"
            raise ParameterError(f"{path}: {where} = an integer of {digits} digits; allowed: integers within "
                                 f"+-{MAX_INTEGER} (2^53; write a decimal number such as 1e20)")
