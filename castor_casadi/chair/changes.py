"""Chair.with_: parameters changed by name, ``NAME.PARAM`` or a plain name (docs/chairs.md, "Naming")."""
from __future__ import annotations

import dataclasses
import functools

from ..parameters import check_value, metadata
from .chair import CASTOR_ENTRIES, COMPLIANCE_ENTRIES, PLAIN, WHEEL_ENTRIES, suggest
from .components import Castor, ChairError, field_meta

#: plain thesis names of a one-castor chair's castor fields (Parameters' a_f1, b_f1)
THESIS_ALIASES = {v: k for k, v in Castor.THESIS_NAMES.items()}
#: plain names with a thesis meaning over several components
THESIS_GROUPS = ("P_f", "r_r", "b_r1")


def component_params(c) -> dict:
    """parameter -> metadata of a castor or fixed wheel (its fields, then its support's p entries)."""
    return dict(_params(type(c), type(c.support)))


@functools.lru_cache(maxsize=None)
def _params(kind, support) -> dict:
    """`component_params` of a component class and support class (the same for every chair: built once)."""
    fields = CASTOR_ENTRIES + COMPLIANCE_ENTRIES if issubclass(kind, Castor) else WHEEL_ENTRIES
    out = {f: field_meta(kind, f) for f in fields}
    return out | {e: field_meta(support, attr) for e, attr in support.ENTRIES.items()}


def plain_names(chair) -> list:
    """Every plain name with_ accepts for this chair."""
    names = list(PLAIN)
    if len(chair.castors) == 1:
        names += list(CASTOR_ENTRIES + COMPLIANCE_ENTRIES) + list(THESIS_ALIASES)
        names += ["P_f"] if chair.load_mode == "shares" else []
    return names + ["r_r"] + (["b_r1"] if _mirrored_pair(chair) else [])


def known_names(chair) -> list:
    return plain_names(chair) + [f"{c.name}.{p}" for c in chair.components for p in component_params(c)]


def apply_changes(chair, changes: dict):
    parts = {"body": {}, "environment": {}, "use": {}}
    comps = {c.name: {} for c in chair.components}
    for key, value in changes.items():
        if key in THESIS_GROUPS:
            _thesis_group(chair, key, check_value(key, value, metadata(key), ChairError), comps)
            continue
        kind, owner, param, meta = _target(chair, key)
        (parts if kind == "part" else comps)[owner][param] = check_value(key, value, meta, ChairError)
    new = {part: dataclasses.replace(getattr(chair, part), **ch) if ch else getattr(chair, part)
           for part, ch in parts.items()}
    castors = tuple(_changed(c, comps[c.name]) for c in chair.castors)
    wheels = tuple(_changed(w, comps[w.name]) for w in chair.wheels)
    return dataclasses.replace(chair, castors=castors, wheels=wheels, **new)


def entry_name(chair, key: str) -> str:
    """The p entry (chair.p_layout()) a parameter name stands for: ``NAME.PARAM`` itself, a plain
    chair-level name itself (r_turn: kappa), a one-castor chair's plain castor name ``f1.PARAM``. Names that
    set several entries (P_f, r_r, b_r1) and chair-level names not in p (a_G, b_G, h_G and the roll and pitch
    inertias in shares mode) are refused."""
    if key in THESIS_GROUPS:
        raise ChairError(f"{key} sets several entries of chair {chair.name}'s p; name one, e.g. "
                         + {"P_f": "f1.share", "r_r": "r1.r", "b_r1": "r1.b"}[key])
    kind, owner, param, _ = _target(chair, key)
    name = ("kappa" if param == "r_turn" else param) if kind == "part" else f"{owner}.{param}"
    if name not in chair.p_layout() and param in COMPLIANCE_ENTRIES:
        raise ChairError(f"{key} is not an entry of chair {chair.name}'s p: castor {owner} does not have that "
                         f"compliance ({param} = {getattr(chair.component(owner), param)!r}); give it a value "
                         "first (--set), which makes it an entry")
    if name not in chair.p_layout():
        raise ChairError(f"{key} is not an entry of chair {chair.name}'s p: in {chair.load_mode} mode the "
                         "centre of mass follows from the shares and h_G and the roll and pitch inertias "
                         "do not act")
    return name


def _target(chair, key: str) -> tuple:
    """("part", body|environment|use, field, metadata) or ("comp", castor or wheel name, param, metadata)
    of a parameter name; an unknown name is refused with close matches."""
    name, dot, param = key.partition(".")
    if dot:
        comp = _component(chair, name, key)
        params = component_params(comp)
        if param not in params:
            raise ChairError(_unknown_param(chair, comp, param, key, params))
        return "comp", name, param, params[param]
    if key in PLAIN:
        return "part", PLAIN[key], key, field_meta(type(getattr(chair, PLAIN[key])), key)
    if key in CASTOR_ENTRIES or key in COMPLIANCE_ENTRIES or key in THESIS_ALIASES:
        castor = _only_castor(chair, key)
        param = THESIS_ALIASES.get(key, key)
        return "comp", castor.name, param, field_meta(Castor, param)
    raise ChairError(f"unknown parameter {key!r} of chair {chair.name}{suggest(key, known_names(chair))}")


def _changed(comp, changes: dict):
    if not changes:
        return comp
    support = comp.support
    attrs = {support.ENTRIES[e]: v for e, v in changes.items() if e in support.ENTRIES}
    fields = {f: v for f, v in changes.items() if f not in support.ENTRIES}
    return dataclasses.replace(comp, support=dataclasses.replace(support, **attrs) if attrs else support, **fields)


def _component(chair, name: str, key: str):
    names = [c.name for c in chair.components]
    if name not in names:
        raise ChairError(f"unknown parameter {key!r}: chair {chair.name} has no castor or wheel {name!r}; "
                         f"it has {', '.join(names)}")
    return chair.component(name)


def _unknown_param(chair, comp, param: str, key: str, params) -> str:
    what = "castor" if isinstance(comp, Castor) else "wheel"
    if param in ("share", "k", "c", "dz"):
        return (f"unknown parameter {key!r}: chair {chair.name} is in {chair.load_mode} mode and {what} "
                f"{comp.name}'s support ({type(comp.support).__name__}) has "
                f"{', '.join(comp.support.ENTRIES)}")
    return f"unknown parameter {key!r}: {what} {comp.name} has no parameter {param!r}{suggest(param, params)}"


def _only_castor(chair, key: str):
    if len(chair.castors) != 1:
        names = [c.name for c in chair.castors]
        raise ChairError(f"{key} names a castor parameter and chair {chair.name} has {len(names)} castors "
                         f"({', '.join(names)}): say which, e.g. {names[0]}.{THESIS_ALIASES.get(key, key)}")
    return chair.castors[0]


def _mirrored_pair(chair) -> bool:
    return len(chair.wheels) == 2 and chair.wheels[0].b > 0 and chair.wheels[1].b == -chair.wheels[0].b


def _thesis_group(chair, key: str, value: float, comps: dict) -> None:
    """P_f: the one castor's share, (1 - P_f)/n on each fixed wheel; r_r: every fixed wheel's radius;
    b_r1: the two mirrored fixed wheels at b = +-b_r1."""
    if key == "P_f":
        if len(chair.castors) != 1:
            raise ChairError(f"P_f = {value!r}: P_f is the thesis's share of its one castor and chair "
                             f"{chair.name} has {len(chair.castors)} castors; set NAME.share of every castor "
                             "and wheel instead (they sum to 1)")
        castor = chair.castors[0]
        if chair.load_mode != "shares":
            raise ChairError(f"P_f = {value!r}: chair {chair.name} is in springs mode, where the loads follow "
                             f"from the springs; set {castor.name}.dz or {castor.name}.k instead")
        comps[castor.name]["share"] = value
        for w in chair.wheels:
            comps[w.name]["share"] = (1.0 - value) / len(chair.wheels)
    elif key == "r_r":
        for w in chair.wheels:
            comps[w.name]["r"] = value
    else:
        if not _mirrored_pair(chair):
            raise ChairError(f"b_r1 = {value!r}: chair {chair.name}'s fixed wheels are not the thesis's mirrored "
                             "pair (two wheels at b = +b_r1, -b_r1); set NAME.b of each instead")
        comps[chair.wheels[0].name]["b"], comps[chair.wheels[1].name]["b"] = value, -value

