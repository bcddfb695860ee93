"""The registry of vector layouts (castor_casadi/layout.py): its API, the name tuples derived from it, the
docs table generated from it, and that every unit printed (C header, CSV headers, params table) is read
from it."""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from castor_casadi import layout
from castor_casadi.cli import main
from castor_casadi.layout import LAMBDA, OUT, QD, REACTION, R, W, Entry, Layout, Q
from castor_casadi.parameters import P_LAYOUT, P_NAMES, Parameters, unit
from castor_casadi.simulation import SimulationResult
from castor_casadi.steady.thesis import OUT_NAMES, R_NAMES, W_NAMES, steady_functions

ROOT = Path(__file__).resolve().parents[1]
MARK = "unit-from-the-registry"


def test_layout_api():
    lay = Layout("v", [Entry("a", "m"), Entry("b", "N", "b", "Eq. 1", "a force")])
    assert lay.names == ("a", "b") and len(lay) == 2 and [e.name for e in lay] == ["a", "b"]
    assert lay.index("b") == 1 and lay.unit("b") == "N" and lay["b"].equation == "Eq. 1" and "a" in lay
    v = lay.pack({"b": 2.0, "a": 1.0})
    np.testing.assert_array_equal(v, [1.0, 2.0])
    assert lay.unpack(v) == {"a": 1.0, "b": 2.0}
    assert lay.header() == ["a [m]", "b [N]"]
    with pytest.raises(KeyError, match="layout v has no entry 'c'; entries: a, b"):
        lay.index("c")
    with pytest.raises(KeyError, match="missing b; unknown c"):
        lay.pack({"a": 1.0, "c": 3.0})
    with pytest.raises(ValueError, match="layout v has 2 entries, the vector 3"):
        lay.unpack([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="duplicate"):
        Layout("w", [Entry("a", "m"), Entry("a", "N")])


def test_the_name_tuples_are_the_layouts():
    assert P_NAMES == P_LAYOUT.names and W_NAMES == W.names and R_NAMES == R.names
    assert OUT_NAMES == OUT.names
    assert LAMBDA["free"].names == LAMBDA["constraint"].names[:4]
    assert [QD.unit(n + "_dot") for n in Q.names] == [u + "/s" for u in Q.units().values()]
    assert W.names[3:] == tuple("lambda_" + n for n in LAMBDA["constraint"].names)
    # p comes from the field metadata: every field but r_turn (which enters as kappa) with its unit
    meta = {f.name: f.metadata for f in dataclasses.fields(Parameters)}
    for e in P_LAYOUT:
        if e.name == "kappa":
            assert e.unit == "1/m"
        else:
            assert (e.unit, e.symbol, e.doc) == (meta[e.name]["unit"], meta[e.name]["symbol"], meta[e.name]["doc"])
    np.testing.assert_array_equal(P_LAYOUT.pack({n: 1.0 for n in P_NAMES}), np.ones(len(P_NAMES)))
    # each entry of every layout has a unit; all but a few derived quantities name their thesis equation
    for lay in layout.layouts().values():
        assert all(e.unit for e in lay), lay.name


def test_steady_outputs_are_packed_by_name():
    """The outputs read by name from the layout equal the multipliers they are defined by (Eqs. 54-56)."""
    p = Parameters.table_ii(phi_x=0.1, r_turn=2.0).to_vector()
    f = steady_functions()
    w = W.unpack(f["steady_solve_behind"](p).full().ravel())
    out = OUT.unpack(f["steady_outputs"](W.pack(w), p).full().ravel())
    assert out["F_t"] == -w["lambda_tangent"] and out["F_P"] == -w["lambda_fixed_velocity"]
    assert out["M_prime_P"] == -w["lambda_fixed_rotation"] == -out["M_minus_P"]
    assert out["F_rear_lateral"] == -w["lambda_B_tangent"] and out["F_n"] == -w["lambda_normal"]
    assert out["delta"] == pytest.approx(w["delta"], abs=1e-15) and out["theta_dot"] == w["theta_dot"]   # atan2 wrap


def test_docs_layouts_table_is_up_to_date():
    assert (ROOT / "docs" / "layouts.md").read_text() == layout.docs_table(), \
        "docs/layouts.md is stale: run python -m castor_casadi.layout"


def _mark(monkeypatch, lay, name):
    monkeypatch.setattr(lay, "entries",
                        tuple(dataclasses.replace(e, unit=MARK) if e.name == name else e for e in lay))


def test_every_printed_unit_comes_from_the_registry(monkeypatch, tmp_path, capsys):
    from codegen.layout import initialisers, layouts, p_table
    for lay, name in ((P_LAYOUT, "phi_x"), (Q, "z_D"), (LAMBDA["constraint"], "fixed_rotation"), (REACTION, "F_t"),
                      (OUT, "M_B3_D"), (OUT, "F_P"), (W, "theta_dot"), (R, "eom_delta"), (layout.SIMULATION, "E")):
        _mark(monkeypatch, lay, name)
    # the generated C header: index macros and the parameter initialisers and table
    header = "\n".join(layouts())
    for macro in ("P_PHI_X 7", "Q_Z_D 5", "LAMBDA_FIXED_ROTATION 5", "REACTION_F_T 0", "OUT_M_B3_D 12",
                  "W_THETA_DOT 2", "R_EOM_DELTA 7"):
        line = next(x for x in header.splitlines() if x.startswith(f"#define CASTOR_{macro}  /* "))
        assert line.endswith(f"[{MARK}] */"), line
    assert f"/* phi_x [{MARK}] */" in "\n".join(initialisers()) and f'"phi_x", "{MARK}"' in p_table()
    assert unit("phi_x") == MARK
    # the simulation CSV header
    one = np.zeros((1, 6))
    res = SimulationResult(t=np.zeros(1), q=one, qd=one, lam=one, reactions=np.zeros((1, 3)),
                           constraint_names=LAMBDA["constraint"].names, caregiver="constraint",
                           reached_steady=True, projections=0, max_violation=0.0, energy=np.zeros(1))
    head, _ = res.columns()
    for col in ("z_D", "lambda_fixed_rotation", "F_t", "E"):
        assert f"{col} [{MARK}]" in head, head
    # the steady CSV header (F_P of the outputs) and the params table
    out = tmp_path / "steady.csv"
    assert main(["steady", "--csv", str(out)]) == 0
    assert f"F_P [{MARK}]" in next(x for x in out.read_text().splitlines() if not x.startswith("#"))
    capsys.readouterr()
    assert main(["params"]) == 0
    assert any(x.split()[1] == "phi_x" and MARK in x for x in capsys.readouterr().out.splitlines()[1:])


def test_units_in_the_conventions_steady_outputs_agree_with_the_registry():
    """docs/conventions.md names the steady outputs' units in prose: each agrees with layout.steady_unit."""
    import re
    text = (ROOT / "docs" / "conventions.md").read_text()
    section = text[text.index("## Steady-state outputs"):]
    section = section[:section.index("\n## ")] if "\n## " in section else section
    seen = {}
    for m in re.finditer(r"((?:`\w+`(?:,\s+)?)+)\s+\(([^,;)]+)", section):
        unit_text = m.group(2).replace("·", " ")
        if re.fullmatch(r"[A-Za-z0-9/^ ]{1,6}", unit_text):
            seen.update(dict.fromkeys(re.findall(r"`(\w+)`", m.group(1)), unit_text))
    assert {"delta", "F_t", "F_n", "M_prime_P", "M_minus_P", "b_P", "M_P", "eigenvalue"} <= set(seen)
    for name, unit_text in seen.items():
        assert layout.steady_unit(name) == unit_text, name
