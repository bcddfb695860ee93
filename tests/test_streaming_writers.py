"""The streaming writers of a sweep (issue 23 item 3): JSON lines, CSV and the printed table, formatted a
chunk of rows at a time by the compiled formatter (castor_casadi.formatter), give the bytes of the
non-streaming writers they replace: ``dumps`` of every `json_points` object, ``np.savetxt(fmt="%.12g")``,
and the table's `lines`; every number is Python's own form (repr, "%.12g", "%W.Pf"), also where the
compiled conversion cannot decide alone (near a rounding tie, powers of two, subnormals)."""
from __future__ import annotations

import io
import json
import re
import struct

import numpy as np
import pytest

from castor_casadi.compiled import formatter as F
from castor_casadi import steady
from castor_casadi.commands.common import dumps
from castor_casadi.output import NonFiniteResultError, comment_block, write_csv
from castor_casadi.provenance import info
from castor_casadi.steady.table import json_points, json_template, presentation

compiled = pytest.mark.skipif(not F.compiled(), reason="no C compiler: Python's formatting is the writer")


def _tricky() -> np.ndarray:
    """Values at the edges of the conversion: zeros, powers of two and ten and their neighbours, the
    smallest and largest doubles, ties of 12 digits, short decimals, random bit patterns."""
    rng = np.random.default_rng(23)
    v = [0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
         1e16, 1e15, 9999999999999998.0, 1e-5, 1e-4, 0.0001, 123456789012.0, 1234567890123.0, 999999999999.5,
         0.5e-4, 0.1, 0.2, 0.3, 1 / 3, 2 / 3, -16.0, 333.3333333333333, 2.8299999999999996, 1e300, -1e-300,
         1.6653345369377348e-16, 2.7755575615628914e-17]
    v += [s * 2.0 ** k for k in range(-1074, 1024, 3) for s in (1, -1)]
    tens = np.array([10.0 ** k for k in range(-320, 308)])
    v += list(tens) + list(np.nextafter(tens, 0)) + list(np.nextafter(tens, np.inf))
    bits = rng.integers(0, 2 ** 63, 20000, dtype=np.uint64)
    r = bits.view(np.float64)
    v += list(r[np.isfinite(r)])
    v += list(rng.standard_normal(5000) * 10.0 ** rng.integers(-20, 20, 5000))
    v += [round(float(x), int(d)) for x, d in zip(rng.standard_normal(3000), rng.integers(0, 17, 3000))]
    v += [struct.unpack("<d", struct.pack("<d", x))[0] + 0.5 for x in range(0, 3000, 7)]
    return np.array(v, float)


@compiled
def test_every_number_is_pythons_own_form():
    x = _tricky()
    for kind, fmt in ((F.REPR, repr), (F.G12, lambda v: "%.12g" % v)):
        t = F.Template([F.Field("", kind, x)], "\n")
        got = F.rows(t, 0, x.size).splitlines()
        bad = [(float(v), g) for v, g in zip(x, got) if g != fmt(float(v))]
        assert bad == [], bad[:5]
    t = F.Template([F.Field("", F.FIXED, x[np.abs(x) < 1e6], 10, 4), F.Field(" ", F.FIXED, x[np.abs(x) < 1e6], 0, 6)])
    assert F.rows(t, 0, len(t.fields[0].column)) == F.rows(t, 0, len(t.fields[0].column), python=True)


@compiled
def test_texts_nan_and_repeated_fields():
    a = np.array([1.5, np.nan, -0.0, 3.0])
    codes = np.array([0, 1, 1, 0])
    t = F.Template([F.Field("[", F.REPR, a, nan="null"), F.Field(", ", F.TEXT, codes, texts=('"x"', "true")),
                    F.Field(", ", F.REPR, a, nan="null"), F.Field(" ", F.FIXED, a, 9, 4, nan="      inf")], "]\n")
    expected = ('[1.5, "x", 1.5    1.5000]\n[null, true, null       inf]\n[-0.0, true, -0.0   -0.0000]\n'
                '[3.0, "x", 3.0    3.0000]\n')
    assert F.rows(t, 0, 4) == expected == F.rows(t, 0, 4, python=True)
    with pytest.raises(ValueError, match="row 1"):
        F.Template([F.Field("", F.REPR, a)]).check_finite(lambda f, row: f"row {row}")


@pytest.fixture(scope="module")
def sweeps():
    """Sweeps with mixed flags (turning centre inside the wheelbase, ill-conditioned b_P, both at once),
    negative zeros (kappa = 0) and, for four_wheel, leading castors."""
    from castor_casadi.chair import builtin
    soft = builtin("four_wheel").with_(**{"f1.k_lat": 5e4, "f1.m_f": 0.5, "f1.m_w": 0.3, "f2.C_alpha": 2000,
                                          "f2.m_f": 0.5, "f2.m_w": 0.3})
    return {"thesis": steady.sweep("thesis", kappa=np.linspace(-8, 8, 401), branch="any"),
            "four_wheel": steady.sweep("four_wheel", kappa=np.linspace(-8, 8, 401), branch="leading"),
            "compliant": steady.sweep(soft, kappa=np.linspace(-1, 1, 9))}   # castors that slip or give


def _old_json(out) -> str:
    return "".join(dumps(p) + "\n" for p in json_points(out))


class _Writes(io.StringIO):
    """A text stream that records the size of each write (the writer's memory: one chunk's text)."""
    def __init__(self):
        super().__init__()
        self.sizes = []

    def write(self, s):
        self.sizes.append(len(s))
        return super().write(s)


@pytest.mark.parametrize("name", ["thesis", "four_wheel", "compliant"])
def test_json_lines_and_table_are_the_bytes_of_the_non_streaming_writer(sweeps, name):
    out = sweeps[name]
    if name != "compliant":
        assert np.count_nonzero(out["flags"]) > 0 and len(np.unique(out["flags"])) >= 3   # mixed flags
    else:
        assert '"alpha": ' in _old_json(out) and "f1.alpha" in presentation(out.target).header()[1]
    n = out["F_P"].size
    old = _old_json(out)
    assert (": -0.0," in old or name != "thesis") and "e-1" in old       # negative zeros, small exponents
    template = json_template(out, info())
    stream = _Writes()
    F.write(stream, template, n, chunk=97)                 # chunks of 97 rows: every boundary case
    assert stream.getvalue() == old == F.rows(template, 0, n, python=True)
    assert max(stream.sizes) <= 97 * max(len(line) + 1 for line in old.splitlines())
    i = int(np.flatnonzero(out["flags"])[0])                # a flagged point is its solve's object too
    assert old.splitlines()[i] == dumps(out.state(i).as_json())
    view = presentation(out.target)
    lines = list(view.lines(out["kappa"], list(json_points(out))))
    table = _Writes()
    table.write("".join(line + "\n" for line in view.header()))
    F.write(table, view.row_template(out), n, chunk=64)
    assert table.getvalue() + lines[-1] + "\n" == "".join(line + "\n" for line in lines)


def test_a_mixed_branch_and_an_infinite_b_p_stream_as_before(sweeps):
    """Columns the solver rarely gives (a chair-level "mixed" branch, b_P = NaN where F_P = 0: null in
    JSON, inf in the table) through the same template."""
    out = sweeps["four_wheel"]
    out = type(out)(dict(out), out._context)
    out["f2.branch"] = out["f2.branch"].copy()
    out["f2.branch"][::3] = "trailing"
    out["b_P"] = out["b_P"].copy()
    out["b_P"][5::7] = np.nan
    out["flags"] = np.zeros_like(out["flags"])            # (warnings come from the unchanged solve)
    n = out["F_P"].size
    text = F.rows(json_template(out, info()), 0, n)
    assert text == _old_json(out)
    points = [json.loads(line) for line in text.splitlines()]
    assert {p["branch"] for p in points} == {"mixed", "leading"} and points[5]["b_P"] is None
    view = presentation(out.target)
    rows = F.rows(view.row_template(out), 0, n).splitlines()
    assert rows == list(view.lines(out["kappa"], list(json_points(out))))[2:-1]
    assert rows[5].split()[3] == "inf"


def _old_csv(header, data, comments) -> str:
    buf = io.StringIO()
    buf.write(comment_block())
    for line in comments:
        buf.write(f"# {line}\n")
    buf.write(",".join(header) + "\n")
    np.savetxt(buf, np.column_stack(data), delimiter=",", fmt="%.12g")
    return buf.getvalue()


@pytest.mark.parametrize("name", ["thesis", "four_wheel", "compliant"])
def test_csv_is_the_bytes_of_savetxt(sweeps, name, tmp_path):
    out = sweeps[name]
    head, columns, comments = presentation(out.target).csv(out, "any", "multibody")
    path = write_csv(tmp_path / "s.csv", head, columns, comments)
    assert path.read_text() == _old_csv(head, columns, comments)
    rows = np.column_stack([np.asarray(c, float) for c in columns])
    assert write_csv(tmp_path / "r.csv", head, rows, comments).read_text() == path.read_text()   # rows alike
    bad = [c.astype(float) for c in columns]
    bad[3][7] = np.nan
    bad[5][7:] = np.inf                                   # the first in row order: row 7, column 3
    with pytest.raises(NonFiniteResultError, match=re.escape(f"row 7, column {head[3]!r}")):
        write_csv(tmp_path / "n.csv", head, bad, comments)
    assert not (tmp_path / "n.csv").exists()              # nothing written (checked before the file opens)
