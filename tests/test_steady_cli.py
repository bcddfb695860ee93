"""`castor-casadi steady` writes what it wrote before the thesis chair became a chair like any other
(one command path, one solver): tests/data/steady_cli.json holds the JSON lines, CSV files and tables of
thesis designs, the thesis chair and the four-wheeled chair at commit 86dd661 (its two wings). Today's
output has the same keys in the same order, the same CSV columns and comments (the provenance aside) and
the same table text; numbers agree to 1e-12 relative (max(1, |x|); the thesis chair's kernel is the one
solver's now, whose last bits differ). Also the command's new reach: --swivel eq23 on any chair."""
import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from castor_casadi.cli import main

PINS = json.loads((Path(__file__).parent / "data" / "steady_cli.json").read_text())
TOL = 1e-12


def run(args, tmp_path):
    path = tmp_path / "points.csv"
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        status = main([str(path) if a == "@" else a for a in args])
    assert status == 0, err.getvalue()
    return (buf.getvalue().replace(str(path), "@"), err.getvalue(),
            path.read_text() if path.exists() else None)


def same(a, b, where):
    """Equal structure, keys in order, strings and booleans equal, numbers to TOL."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), (where, list(a), list(b) if isinstance(b, dict) else b)
        for k in a:
            if k != "provenance":
                same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert isinstance(b, (int, float)) and abs(a - b) <= TOL * max(1.0, abs(a)), (where, a, b)
    else:
        assert a == b, (where, a, b)


def numbers(line):
    return [float(x) for x in line.split(",")]


@pytest.mark.parametrize("name", sorted(PINS))
def test_output_is_pinned(name, tmp_path):
    pin = PINS[name]
    stdout, stderr, csv = run(pin["args"], tmp_path)
    assert stderr == pin["stderr"]
    if "--json" in pin["args"]:
        got, want = [json.loads(x) for x in stdout.splitlines()], [json.loads(x) for x in pin["stdout"].splitlines()]
        same(want, got, name)
        assert all(list(p)[-1] == "provenance" for p in got)
    elif csv is None:
        assert stdout == pin["stdout"]                       # the table, to its printed digits
    else:
        assert stdout == pin["stdout"]
        comments = [x for x in csv.splitlines() if x.startswith("#")]
        wanted = [x for x in pin["csv"].splitlines() if x.startswith("#")]
        assert comments[2:] == wanted[2:]                     # the first two lines: provenance
        rows, stored = ([x for x in text.splitlines() if not x.startswith("#")] for text in (csv, pin["csv"]))
        assert rows[0] == stored[0] and len(rows) == len(stored)      # the header: columns and units
        for got, want in zip(rows[1:], stored[1:]):
            for x, y in zip(numbers(got), numbers(want)):
                # %.12g: 12 significant digits are printed
                assert abs(x - y) <= max(TOL, 1e-11 * abs(y)) or (math.isclose(x, y, abs_tol=1e-14)), (got, want)


def test_swivel_eq23_on_any_chair(tmp_path, capsys):
    """--swivel eq23 on the four-wheeled chair: each castor's Eq. 23 row; its upright castor f2 keeps its
    lateral force (no rolling-resistance couple on a vertical axis), the modified f1's changes."""
    from castor_casadi import steady
    assert main(["steady", "--chair", "four_wheel", "--swivel", "eq23", "--r-turn", "2", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    ref = steady.solve("four_wheel", 0.5, swivel="eq23")
    multibody = steady.solve("four_wheel", 0.5)
    assert point["castors"][0]["F_t"] == ref.castor("f1").F_t and point["F_P"] == ref.F_P
    assert abs(ref.castor("f1").F_t - multibody.castor("f1").F_t) > 0.1
    assert abs(ref.castor("f2").F_t - multibody.castor("f2").F_t) <= 1e-12 * ref.castor("f2").F_n
    path = tmp_path / "eq23.csv"
    assert main(["steady", "--chair", "four_wheel", "--swivel", "eq23", "--curvature", "0,0.5", "--csv",
                 str(path)]) == 0
    lines = path.read_text().splitlines()
    assert any(x.startswith("# castor_casadi steady, chair four_wheel (f1, f2), branch=stable (per castor), "
                            "swivel=eq23") for x in lines)
