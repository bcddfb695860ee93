"""The import rules of docs/architecture.md, read from the source (as test_startup.py reads start-up imports).

Every module of the package belongs to a room (a sub-package, or a module at the top level), and every
room to a layer. Data flows down the layers, never back up: a module imports (at module level or inside
a function alike) only from its own layer or the layers below it; only the top layer (studies, explore,
bench, commands, cli) imports the command line; plotting and the sympy derivations load only where the
doc says. The rules are checked on the import statements (`ast`), so a violation fails here before it
shows as a slow start-up or an import cycle; `test_a_violation_is_caught` feeds each rule a synthetic
breach.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "castor_casadi"

#: the rooms of each layer, bottom up (docs/architecture.md, "The layers"); a layer's number orders it
LAYERS = {
    0: ("castor_casadi", "layout", "parameters", "limits", "io", "output", "provenance", "interrupts",
        "transaction", "progress"),                                 # the floor: vectors, values, files
    1: ("chair",),                                                  # chairs as data
    2: ("mechanics",),                                              # the symbolic multibody model
    3: ("bindings", "model", "compiled"),                           # chair -> CasADi Functions, compiled
    4: ("implicit", "fmu"),                                         # exports of the model
    5.0: ("steady",),                                               # numerics, in the order they use
    5.1: ("static",),                                               # each other: the steady state first,
    5.2: ("simulation", "simulation_kernels"),                      # the design optimiser last
    5.3: ("stability",),
    5.4: ("vehicles",),
    5.5: ("design",),
    6: ("studies", "explore", "bench", "commands", "cli", "__main__"),    # the top: thin over the library
}
LAYER = {room: layer for layer, rooms in LAYERS.items() for room in rooms}
#: the rooms that may import the command line (castor_casadi.commands, castor_casadi.cli)
TOP = LAYERS[6]
COMMAND_LINE = ("commands", "cli", "__main__")
#: third-party modules and the rooms that may import them at module level (elsewhere: inside the function
#: that needs them, so that a command that draws nothing never loads a plotting library)
MODULE_LEVEL_ONLY_IN = {"matplotlib": (), "bokeh": ("explore",), "panel": ("explore",), "sympy": ("bench",)}
#: at most this many modules directly in castor_casadi/ (counting __init__.py and __main__.py)
MAX_TOP_LEVEL = 20
#: the imports up a layer that docs/architecture.md names as known exceptions: (module, room) -> why
KNOWN_UPWARD = {
    ("castor_casadi.output", "compiled"): "the CSV writer formats its rows with the compiled formatter "
    "(compiled.formatter, imported inside write_csv)",
    ("castor_casadi.steady.compliant", "stability"): "the compliant castors' steady state is refined on "
    "stability.linear's constraint-mode model and linearisation (inside the functions that need them)",
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def room(name: str) -> str:
    """The room of a module name inside the package: its first component below castor_casadi."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def imports(name: str, source: str, is_package: bool = False):
    """(imported module, line, at module level) of every import of module `name`; ``from X import Y``
    gives X.Y when Y may be a module (the checks then place it in Y's room)."""
    package = name if is_package else name.rpartition(".")[0]
    tree = ast.parse(source)
    top = {id(n) for n in tree.body}
    top |= {id(n) for stmt in tree.body if isinstance(stmt, (ast.If, ast.Try)) for n in ast.walk(stmt)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno, id(node) in top
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            for a in node.names:
                yield (f"{module}.{a.name}" if module == "castor_casadi" else module), node.lineno, id(node) in top


def violations(name: str, source: str, is_package: bool = False) -> list[str]:
    """The rules of docs/architecture.md that module `name` (its source text) breaks, one line each."""
    out = []
    src = room(name)
    for target, line, module_level in imports(name, source, is_package):
        where = f"{name}:{line} imports {target}"
        if target.split(".")[0] == "castor_casadi":
            dst = room(target)
            if (dst.startswith("__") and dst.endswith("__") and dst != "__main__") or dst == src:
                continue                                  # the package's own names (__version__) or the room's
            if dst not in LAYER:
                out.append(f"{where}: room {dst!r} is in no layer (add it to docs/architecture.md and LAYERS)")
            elif src in LAYER and LAYER[dst] > LAYER[src] and (name, dst) not in KNOWN_UPWARD:
                out.append(f"{where}: layer {LAYER[dst]:g} ({dst}) above layer {LAYER[src]:g} ({src})")
            if dst in COMMAND_LINE and src not in TOP:
                out.append(f"{where}: the library never imports the command line")
        else:
            lib = target.split(".")[0]
            if module_level and lib in MODULE_LEVEL_ONLY_IN and src not in MODULE_LEVEL_ONLY_IN[lib]:
                allowed = ", ".join(MODULE_LEVEL_ONLY_IN[lib]) or "no room"
                out.append(f"{where} at module level: only {allowed} may (import it where it is used)")
    return out


def package_modules():
    return sorted(PACKAGE.rglob("*.py"))


def test_the_top_level_has_at_most_20_modules():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= MAX_TOP_LEVEL, f"{len(top)} modules in castor_casadi/: {', '.join(top)}"
    rooms = {p.stem for p in PACKAGE.glob("*.py")} | {p.name for p in PACKAGE.iterdir()
                                                       if (p / "__init__.py").is_file()}
    assert sorted(rooms - set(LAYER) - {"__init__"}) == []            # every room has its layer


def test_every_room_is_on_the_map():
    """docs/architecture.md names every room of the package (and no room that is gone)."""
    doc = (ROOT / "docs" / "architecture.md").read_text()
    rooms = {p.stem for p in PACKAGE.glob("*.py")} | {p.name for p in PACKAGE.iterdir()
                                                       if (p / "__init__.py").is_file()}
    missing = sorted(r for r in rooms - {"__init__"} if f"`{r}" not in doc)
    assert missing == [], f"docs/architecture.md does not name {missing}"
    gone = sorted(r for r in LAYER if r != "castor_casadi" and r not in rooms)
    assert gone == [], f"LAYERS names rooms that do not exist: {gone}"


def test_imports_follow_the_rules():
    found = []
    for path in package_modules():
        found += violations(module_name(path), path.read_text(), path.name == "__init__.py")
    assert found == [], "\n".join(found)


def test_every_known_exception_is_still_needed_and_documented():
    doc = (ROOT / "docs" / "architecture.md").read_text()
    for (name, dst), why in KNOWN_UPWARD.items():
        path = PACKAGE.joinpath(*name.split(".")[1:]).with_suffix(".py")
        assert any(room(target) == dst for target, _, _ in imports(name, path.read_text())), (name, dst, why)
        assert f"`{name.removeprefix('castor_casadi.')}`" in doc, f"docs/architecture.md does not name {name}"


def test_a_castor_property_is_declared_once():
    """A castor's parameters are the number fields of the chair's `Castor` record (units, ranges, docs
    there): the component reads exactly those (CASTOR_KEYS), the compliances (a structure of their own)
    aside."""
    import dataclasses

    from castor_casadi.chair.components import COMPLIANCE_DEFAULTS, Castor
    from castor_casadi.mechanics.components import CASTOR_KEYS
    fields = tuple(f.name for f in dataclasses.fields(Castor) if f.type in ("float", float))
    assert tuple(k for k in fields if k not in COMPLIANCE_DEFAULTS) == CASTOR_KEYS
    assert set(COMPLIANCE_DEFAULTS) <= set(fields)


@pytest.mark.parametrize("name, source, expected", [
    ("castor_casadi.mechanics.bad", "from ..design import builder\n", "layer 5.5 (design) above layer 2"),
    ("castor_casadi.steady.bad", "def f():\n    from ..design.registry import OPTIONS\n", "above layer 5"),
    ("castor_casadi.design.bad", "from ..commands.common import parse_assignments\n",
     "the library never imports the command line"),
    ("castor_casadi.chair.bad", "from castor_casadi import design\n", "layer 5.5 (design) above layer 1"),
    ("castor_casadi.steady.bad", "import matplotlib.pyplot as plt\n", "only no room may"),
    ("castor_casadi.design.bad", "from bokeh.plotting import figure\n", "only explore may"),
    ("castor_casadi.model", "import sympy\n", "only bench may"),
    ("castor_casadi.layout", "from .newroom import x\n", "room 'newroom' is in no layer"),
])
def test_a_violation_is_caught(name, source, expected):
    found = violations(name, source)
    assert len(found) >= 1 and any(expected in v for v in found), found


@pytest.mark.parametrize("name, source", [
    ("castor_casadi.design.ok", "from ..steady import solve\nfrom ..stability import masses\n"),
    ("castor_casadi.steady.ok", "def f():\n    import matplotlib.pyplot as plt\n"),
    ("castor_casadi.studies.ok", "from ..cli import guarded\n"),
    ("castor_casadi.explore.ok", "import panel as pn\nfrom ..design import chairs\n"),
    ("castor_casadi.bench.ok", "import sympy\nfrom ..commands import optimise\n"),
])
def test_what_the_rules_allow_passes(name, source):
    assert violations(name, source) == []
