"""Chair files (TOML; docs/chairs.md, "Chair files"): read with tomllib, written with tomli-w.

Sections: ``[chair]`` (name and the body: m_wc, I_B3_G, a_P, b_P, a_G, b_G, h_G, I_B1_G, I_B2_G),
``[load] mode = "shares" | "springs"``, ``[environment]`` (an optional ``surface`` first, then g, f_rf,
f_rr, mu, and the floor's grade and cross_slope, written only when not 0), ``[use]`` (v_wc, r_turn, F_P,
M_P), ``[[castor]]`` (name, a_f, b_f, the castor's thesis-named parameters, r_c, c_delta, ``load_share`` or
``k``/``c``/``dz``, and ``modify = true | false``: whether a design changes it) and ``[[wheel]]`` (name,
a, b, r and the same support keys); ``k = inf`` is a rigid support. A file with none of [chair], [load],
[[castor]], [[wheel]] is today's single-castor design file (Parameters.from_toml's format) and loads as the
thesis-shaped chair. Every refusal names the file, the section (and castor or wheel), the key, the value
and the allowed range.
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import re
from pathlib import Path

from ..parameters import ParameterError, Parameters, check_value
from .builtins import BUILTINS, builtin
from .chair import FLOOR_ENTRIES, LOAD_MODES, Chair, suggest
from .components import (Body, Castor, ChairError, Environment, FixedWheel, Rigid, Share, Spring, Use,
                         field_meta, number_fields)

CHAIR_SECTIONS = ("chair", "load", "castor", "wheel")       # any of them: a chair file, else a design file
SECTIONS = ("chair", "load", "environment", "use", "castor", "wheel")
SUPPORT_KEYS = ("load_share", "k", "c", "dz")
_PARTS = {"chair": Body, "environment": Environment, "use": Use}


@contextlib.contextmanager
def _at(where: str):
    """Prefix the message of a refusal raised inside with its place in the file."""
    try:
        yield
    except ParameterError as exc:
        raise ChairError(f"{where}: {exc}") from None


def from_toml(path) -> Chair:
    from ..limits import read_toml                  # a regular file, bounded, not empty (issue 24)
    path = Path(path)
    try:
        data = read_toml(path, "a chair file")
    except ParameterError as exc:
        raise ChairError(str(exc)) from None
    return from_mapping(data, str(path), default_name=_name_from(path.stem))


def from_mapping(data: dict, source: str = "mapping", default_name: str = "chair") -> Chair:
    """A chair from parsed TOML (``source`` names the file in messages)."""
    if not any(key in data for key in CHAIR_SECTIONS):
        data, floor = _design_floor(data)
        try:
            params = Parameters.from_mapping(data, source)
        except ParameterError as exc:
            text = str(exc)
            raise ChairError(text if text.startswith(f"{source}: ") else f"{source}: {text}") from None
        chair = Chair.from_parameters(params, default_name)
        with _at(f"{source}: [environment]"):
            return chair.with_(**floor) if floor else chair
    for key, value in data.items():
        if key not in SECTIONS:
            what = f"section [{key}]" if isinstance(value, dict) else f"key {key!r}"
            hint = suggest(key, SECTIONS, listing=False)
            raise ChairError(f"{source}: unknown {what} at the top level{hint}; allowed: [chair], "
                             "[load], [environment], [use], [[castor]], [[wheel]]")
    for key in ("chair", "load", "environment", "use"):
        if key in data and not isinstance(data[key], dict):
            raise ChairError(f"{source}: {key} = {data[key]!r} must be a section [{key}]")
    load = dict(data.get("load", {}))
    mode = load.pop("mode", "shares")
    with _at(f"{source}: [load]"):
        _no_more(load, ["mode"])
        if mode not in LOAD_MODES:
            raise ChairError(f"mode = {mode!r} is unknown; allowed: {', '.join(repr(m) for m in LOAD_MODES)}")
    body_table = dict(data.get("chair", {}))
    name = body_table.pop("name", default_name)
    env_table = dict(data.get("environment", {}))
    surface = env_table.pop("surface", None)
    parts = {}
    for section, table in (("chair", body_table), ("environment", env_table), ("use", data.get("use", {}))):
        cls = _PARTS[section]
        with _at(f"{source}: [{section}]"):
            _no_more(table, [f.name for f in number_fields(cls)] + {"chair": ["name"], "environment": ["surface"]}
                     .get(section, []))
            values = {k: _checked(k, v, field_meta(cls, k)) for k, v in table.items()}
            base = cls().on(surface) if section == "environment" and surface is not None else cls()
            parts[section] = dataclasses.replace(base, **values)
    castors = [_component(Castor, t, i, mode, source) for i, t in enumerate(_tables(data, "castor", source))]
    wheels = [_component(FixedWheel, t, i, mode, source) for i, t in enumerate(_tables(data, "wheel", source))]
    with _at(source):
        chair = Chair(name, parts["chair"], tuple(castors), tuple(wheels), mode, parts["environment"], parts["use"])
    return chair


def _design_floor(data: dict) -> tuple[dict, dict]:
    """A design file's floor (grade, cross_slope at the top level or in [environment], which Parameters do
    not have: the thesis's floor is level) taken out of its data: (the rest, the floor)."""
    floor = {k: data[k] for k in FLOOR_ENTRIES if k in data}
    env = data.get("environment")
    if isinstance(env, dict):
        floor |= {k: env[k] for k in FLOOR_ENTRIES if k in env}
    if not floor:
        return data, {}
    rest = {k: v for k, v in data.items() if k not in FLOOR_ENTRIES}
    if isinstance(env, dict):
        rest["environment"] = {k: v for k, v in env.items() if k not in FLOOR_ENTRIES}
    return rest, floor


def _tables(data: dict, key: str, source: str) -> list:
    from ..limits import MAX_WHEELS
    tables = data.get(key, [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise ChairError(f"{source}: {key} must be an array of tables [[{key}]], one per {key}")
    if len(tables) > MAX_WHEELS:
        raise ChairError(f"{source}: {len(tables)} [[{key}]] tables; allowed: at most {MAX_WHEELS} per chair (its "
                         "model and compiled C grow with every one)")
    return tables


def _component(cls, table: dict, i: int, mode: str, source: str):
    kind = "castor" if cls is Castor else "wheel"
    table = dict(table)
    label = table.get("name", f"#{i + 1}")
    where = f"{source}: [[{kind}]] {label}"
    fields = [f.name for f in number_fields(cls)]
    with _at(where):
        _no_more(table, ["name"] + fields + list(SUPPORT_KEYS) + (["modify"] if cls is Castor else []))
        for key in ["name"] + fields[:2]:
            if key not in table:
                raise ChairError(f"{key} is missing; every [[{kind}]] needs name and "
                                 f"{' and '.join(fields[:2])} (its position on the chair, m from B)")
        name = table.pop("name")
        extra = {"modify": table.pop("modify")} if "modify" in table else {}
        support = _support({k: table.pop(k) for k in SUPPORT_KEYS if k in table}, mode, kind)
        values = {k: _checked(k, v, field_meta(cls, k)) for k, v in table.items()}
        return cls(name, **values, support=support, **extra)


def _support(keys: dict, mode: str, kind: str):
    if mode == "shares":
        for key in ("k", "c", "dz"):
            if key in keys:
                raise ChairError(f"{key} = {keys[key]!r} is a springs-mode key and [load] mode = 'shares'; "
                                 "allowed in shares mode: load_share")
        if "load_share" not in keys:
            raise ChairError("load_share is missing; shares mode needs load_share (the fraction of m_wc g, "
                             "in [0, 1]) on every castor and wheel")
        return Share(_checked("load_share", keys["load_share"], field_meta(Share, "fraction")))
    if "load_share" in keys:
        raise ChairError(f"load_share = {keys['load_share']!r} is a shares-mode key and [load] mode = "
                         "'springs'; allowed in springs mode: k, c, dz")
    if "k" not in keys:
        raise ChairError("k is missing; springs mode needs k (N/m, in (0, inf); k = inf: a rigid support) on "
                         "every castor and wheel")
    dz = _checked("dz", keys.get("dz", 0.0), field_meta(Spring, "dz"))
    if keys["k"] == math.inf:
        if keys.get("c", 0.0) != 0.0:
            raise ChairError(f"c = {keys['c']!r} N s/m with k = inf: a rigid support has no damper; allowed "
                             "with k = inf: c = 0 or no c")
        return Rigid(dz)
    return Spring(_checked("k", keys["k"], field_meta(Spring, "k")),
                  _checked("c", keys.get("c", 0.0), field_meta(Spring, "c")), dz)


def _checked(key: str, value, meta) -> float:
    """A number of the file: in its range and within the model's (`limits.model_refusal`: checked
    before the chair is built, whose statics a spring of 1e308 N/m would make singular)."""
    from ..limits import model_refusal
    value = check_value(key, value, meta, ChairError)
    reason = model_refusal(key, value, meta)
    if reason:
        raise ChairError(reason)
    return value


def _no_more(table: dict, allowed) -> None:
    for key in table:
        if key not in allowed:
            raise ChairError(f"unknown key {key!r}{suggest(key, allowed)}")


def _name_from(stem: str) -> str:
    """A chair name from a file name: characters other than letters, digits and _ become _."""
    name = re.sub(r"\W", "_", stem, flags=re.ASCII)
    return name if name[:1].isalpha() else "chair_" + name


# --- writing ------------------------------------------------------------------------------------------------
def to_mapping(chair: Chair) -> dict:
    """The chair as the TOML tables of a chair file (None values left out)."""
    def numbers(obj):                     # a castor's compliances only where it has them (issue 20)
        return {f.name: getattr(obj, f.name) for f in number_fields(type(obj)) if getattr(obj, f.name) is not None
                and not (f.metadata.get("compliance") and getattr(obj, f.name) == f.default)}

    def support(s):
        if isinstance(s, Share):
            return {"load_share": s.fraction}
        if isinstance(s, Rigid):
            return {"k": math.inf, "dz": s.dz}
        return {"k": s.k, "c": s.c, "dz": s.dz}

    floor = {k: v for k, v in numbers(chair.environment).items() if k not in FLOOR_ENTRIES or v != 0.0}
    return {"chair": {"name": chair.name} | numbers(chair.body), "load": {"mode": chair.load_mode},
            "environment": floor, "use": numbers(chair.use),
            "castor": [{"name": c.name} | numbers(c) | support(c.support)
                       | ({} if c.modify is None else {"modify": c.modify}) for c in chair.castors],
            "wheel": [{"name": w.name} | numbers(w) | support(w.support) for w in chair.wheels]}


def to_toml(chair: Chair) -> str:
    """The chair file's text: the sections, then one [[castor]] / [[wheel]] table per component (written
    as such, not as inline tables, whatever their length)."""
    import tomli_w
    data = to_mapping(chair)
    lists = {key: data.pop(key) for key in ("castor", "wheel")}
    text = tomli_w.dumps(data)
    for key, tables in lists.items():
        text += "".join(f"\n[[{key}]]\n" + tomli_w.dumps(table) for table in tables)
    return "# castor_casadi chair file (SI units, thesis symbols; layout and rules: docs/chairs.md)\n" + text


def save_toml(chair: Chair, path) -> None:
    """Write the chair file whole (``-``: standard output), with the provenance as comments."""
    from ..output import write_toml
    write_toml(path, to_toml(chair))


def load_chair(name_or_path) -> Chair:
    """A built-in chair by name (BUILTINS) or a chair file (``*.toml``, or any existing file)."""
    text = str(name_or_path)
    if text in BUILTINS:
        return builtin(text)
    if text.endswith(".toml") or Path(text).exists():
        return from_toml(text)
    return builtin(text)                    # refused, listing the built-ins



def as_design(design):
    """A design as the library takes it: a built-in chair's name or a chair file (a str or path) loaded
    (`load_chair`); a Chair or thesis Parameters as it is."""
    if isinstance(design, (str, os.PathLike)):
        return load_chair(design)
    return design


def as_chair(design) -> Chair:
    """`as_design`, with thesis Parameters as their thesis-shaped chair (`Chair.from_parameters`), for
    what runs on chair models only."""
    design = as_design(design)
    return Chair.from_parameters(design) if isinstance(design, Parameters) else design
