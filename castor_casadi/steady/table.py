"""What `castor-casadi steady` writes and prints, from the one solver's results: one JSON object per
point, the CSV columns with their comment lines, and the printed table.

Every chair gets the same JSON object (`ChairSteadyState.as_json`: a chair with one castor also has the
thesis's top-level castor keys). The CSV file and the table come in two presentations, chosen by
`presentation`: the thesis's (thesis `Parameters` and thesis-shaped chairs: one column per output of
`castor_casadi.steady.thesis`, the Parameters in the comments) and the chair's (chair-level columns, then
``NAME.*`` per castor, the chair's p entries in the comments).
"""
from __future__ import annotations

import json

import numpy as np

from ..layout import STEADY_DERIVED, steady_unit
from ..mechanics.floor import FLOOR_KEYS
from ..parameters import unit
from .checks import FLAGS
from .equations import COMPLIANT_KEYS, COMPLIANT_OUT
from .results import CASTOR_JSON_KEYS, CHAIR_JSON_KEYS, ONE_CASTOR_KEYS
from .target import Target

_FLAGS_TEXT = ("flags: sum of " + ", ".join(f"{bit} {name}" for name, bit in FLAGS.items())
               + " (castor_casadi.steady.checks)")
_B_P_TEXT = "b_P = M_minus_P / F_P (Eq. 22) is left out: it is infinite where F_P = 0"
_UNITS = "units: kappa 1/m, delta rad, forces N, moments N m, b_P m (docs/conventions.md); warnings: see --json"
#: rows per chunk of the streaming writers (their memory: a chunk's text and codes, not the sweep's)
CHUNK_ROWS = 4096


def json_points(out, slab: int = 10_000):
    """The points of a sweep (`sweep.SweepResult`) as the JSON objects of `ChairSteadyState.as_json`,
    converted a slab at a time (Python floats for a whole sweep at once would cost more memory than
    the sweep); a flagged point's warnings come from its state (`SweepResult.state`)."""
    t = out.target
    castors, wheels, n = t.castors, t.wheels, out["F_P"].size
    chair_keys = [k for k in CHAIR_JSON_KEYS if k != "branch"]
    extra = COMPLIANT_KEYS if t.compliant else ()           # castors that slip or give: alpha, y_D
    castor_keys = [k for k in CASTOR_JSON_KEYS if k != "name"] + list(extra)
    pose = [k for k in ("z_B", "zeta_y", "zeta_x") if k in out]
    floor = [k for k in FLOOR_KEYS if k in out]
    for start in range(0, n, slab):
        part = {k: out[k][start:start + slab].tolist() for k in (*chair_keys, *pose, *floor, "flags")}
        own = {c: {k: out[f"{c}.{k}"][start:start + slab].tolist() for k in castor_keys} for c in castors}
        fixed = {w: out[f"{w}.F_n"][start:start + slab].tolist() for w in wheels}
        for j in range(len(part["flags"])):
            lists = [{"name": c} | {k: own[c][k][j] for k in castor_keys} for c in castors]
            point = {k: lists[0][k] for k in ONE_CASTOR_KEYS + extra} if len(castors) == 1 else {}
            branches = {c["branch"] for c in lists}
            for k in CHAIR_JSON_KEYS:
                point[k] = (branches.pop() if len(branches) == 1 else "mixed") if k == "branch" else part[k][j]
            if point["b_P"] != point["b_P"]:            # NaN: F_P = 0, b_P infinite
                point["b_P"] = None
            if pose:
                point["pose"] = {k: part[k][j] for k in pose}
            point |= {k: part[k][j] for k in floor}
            point["castors"] = lists
            point["wheels"] = ([{"name": c["name"], "kind": "castor", "F_n": c["F_n"], "F_lateral": c["F_t"]}
                                for c in lists]
                               + [{"name": w, "kind": "fixed", "F_n": fixed[w][j],
                                   "F_lateral_axle_sum": part["F_rear_lateral"][j]} for w in wheels])
            point["warnings"] = out.state(start + j).warnings if part["flags"][j] else []
            yield point


class _Column:
    """A JSON value of every point in `json_template`: the column ``values`` (floats, bools or strings) or,
    with ``texts``, a function (start, stop) -> codes into them."""

    def __init__(self, values, nan=None, texts=None):
        self.values, self.nan, self.texts = values, nan, texts


def _branch_codes(out, castors):
    """The chair-level branch of rows start:stop (`results.chair_branch`): 0 leading, 1 trailing, 2 mixed."""
    def codes(start, stop):
        trailing = [out[f"{c}.branch"][start:stop] == "trailing" for c in castors]
        every, some = np.logical_and.reduce(trailing), np.logical_or.reduce(trailing)
        return np.where(every, 1, np.where(some, 2, 0))
    return codes


def json_template(out, provenance: dict):
    """The JSON lines of a sweep's points (`json_points`, each with ``provenance`` last, as
    `commands.common.dumps` writes it) as a `formatter.Template`: the same bytes, formatted a chunk
    of rows at a time (`write_json_lines`). A point's warnings come from its state where it is flagged."""
    from ..compiled import formatter as F
    t = out.target
    castors, wheels = t.castors, t.wheels
    extra = COMPLIANT_KEYS if t.compliant else ()           # castors that slip or give: alpha, y_D
    castor_keys = [k for k in CASTOR_JSON_KEYS if k != "name"] + list(extra)
    flags = out["flags"]

    def warnings(start, stop):
        flagged = np.flatnonzero(flags[start:stop])
        warn.field.texts = ("[]", *map(json.dumps, out.warnings(start + flagged)))
        codes = np.zeros(stop - start)
        codes[flagged] = np.arange(1, flagged.size + 1)
        return codes
    chair = {k: _Column(out[k], nan="null" if k == "b_P" else None) for k in CHAIR_JSON_KEYS if k != "branch"}
    chair["branch"] = _Column(_branch_codes(out, castors), texts=('"leading"', '"trailing"', '"mixed"'))
    point = {k: _Column(out[f"{castors[0]}.{k}"]) for k in ONE_CASTOR_KEYS + extra} if len(castors) == 1 else {}
    point |= {k: chair[k] for k in CHAIR_JSON_KEYS}
    pose = [k for k in ("z_B", "zeta_y", "zeta_x") if k in out]
    if pose:
        point["pose"] = {k: _Column(out[k]) for k in pose}
    point |= {k: _Column(out[k]) for k in FLOOR_KEYS if k in out}
    point["castors"] = [{"name": c} | {k: _Column(out[f"{c}.{k}"]) for k in castor_keys} for c in castors]
    point["wheels"] = ([{"name": c, "kind": "castor", "F_n": _Column(out[f"{c}.F_n"]),
                         "F_lateral": _Column(out[f"{c}.F_t"])} for c in castors]
                       + [{"name": w, "kind": "fixed", "F_n": _Column(out[f"{w}.F_n"]),
                           "F_lateral_axle_sum": chair["F_rear_lateral"]} for w in wheels])
    warn = _Column(warnings, texts=("[]",))
    point["warnings"] = warn
    point["provenance"] = provenance
    template = F.Template([], "\n")
    template.tail = _compose(point, template) + "\n"
    return template


def _compose(obj, template) -> str:
    """Append the fields of JSON value ``obj`` (nested dicts and lists of constants and `_Column`s) to
    ``template``; returns the literal text after the last field."""
    from ..compiled import formatter as F
    text = ""
    if isinstance(obj, _Column):
        v = obj.values
        if obj.texts is not None:
            field = F.Field(text, F.TEXT, v, texts=obj.texts)
            obj.field = field
        elif np.asarray(v).dtype.kind == "b":
            field = F.Field(text, F.TEXT, v, texts=("false", "true"))
        elif np.asarray(v).dtype.kind in "US":
            field = F.Field(text, F.TEXT, None)
            field.column = _string_codes(v, field, json.dumps)
        else:
            field = F.Field(text, F.REPR, v, nan=obj.nan)
        template.fields.append(field)
        return ""
    if isinstance(obj, dict):
        text, first = "{", True
        for k, v in obj.items():
            text += ("" if first else ", ") + json.dumps(k) + ": "
            first = False
            text = _glue(text, v, template)
        return text + "}"
    if isinstance(obj, list):
        text = "["
        for i, v in enumerate(obj):
            text = _glue(text + ("" if i == 0 else ", "), v, template)
        return text + "]"
    return json.dumps(obj)                      # (constants: names, kinds, the provenance's strings)


def _string_codes(values, field, text):
    """(start, stop) -> codes of the strings ``values[start:stop]`` into ``field.texts`` (``text`` of each
    distinct string, set chunk by chunk)."""
    def codes(start, stop):
        names, inverse = np.unique(values[start:stop], return_inverse=True)
        field.texts = tuple(text(str(n)) for n in names)
        return inverse.reshape(-1)
    return codes


def _glue(text: str, value, template) -> str:
    """``text`` then ``value``: constants join the literal, a field takes the literal before it."""
    n = len(template.fields)
    after = _compose(value, template)
    if len(template.fields) == n:
        return text + after
    template.fields[n].lit = text + template.fields[n].lit
    return after


class _Thesis:
    """The thesis's CSV columns and table (thesis Parameters, thesis-shaped chairs)."""
    csv_keys = ("delta", "z_D", "F_t", "F_l", "F_n", "F_P", "M_prime_P", "M_minus_P", "M_P", "F_rear_lateral",
                "eigenvalue", "residual")

    def __init__(self, t: Target):
        self.t, self.castor = t, t.castors[0]

    def column(self, out, k):
        return out[f"{self.castor}.{k}"] if k in ("delta", "z_D", "F_t", "F_l", "F_n") else out[k]

    def csv(self, out, branch: str, swivel: str) -> tuple:
        """(header, columns, comments) of the CSV file (`output.write_csv`)."""
        keys = self.csv_keys
        head = ([f"kappa [{unit('kappa')}]"] + [f"{k} [{steady_unit(k)}]" for k in keys]
                + [f"trailing [{STEADY_DERIVED.unit('branch')}]"]      # the branch as a 0/1 column
                + [f"{k} [{STEADY_DERIVED.unit(k)}]" for k in ("stable", "flags")])
        data = ([out["kappa"]] + [self.column(out, k) for k in keys]
                + [out[f"{self.castor}.branch"] == "trailing", out["stable"], out["flags"]])
        comments = [f"castor_casadi steady, branch={branch}, swivel={swivel}", _B_P_TEXT,
                    "eigenvalue = d delta_dot / d delta (negative: stable); " + _FLAGS_TEXT]
        source = self.t.source
        params = source if self.t.thesis else source.to_parameters()
        return head, data, comments + [f"{k} = {v!r}" for k, v in params.as_dict().items()]

    def lines(self, kappa, points):
        yield (f"{'kappa':>8} {'delta':>10} {'F_t':>10} {'F_P':>10} {'M_prime_P':>10} {'b_P':>9} "
               f"{'M_P':>9}  branch    stable  warnings")
        for k, p in zip(kappa, points):
            b_P = "inf" if p["b_P"] is None else f"{p['b_P']:9.4f}"
            yield (f"{k:8.4f} {p['delta']:10.6f} {p['F_t']:10.4f} {p['F_P']:10.4f} {p['M_prime_P']:10.4f} "
                   f"{b_P:>9} {p['M_P']:9.4f}  {p['branch']:<9} {'yes' if p['stable'] else 'no':<6}  "
                   f"{len(p['warnings'])}")
        yield _UNITS

    def header(self) -> list:
        """The lines of `lines` before the rows."""
        return list(self.lines((), ()))[:-1]

    def footer(self) -> str:
        """The line of `lines` after the rows."""
        return list(self.lines((), ()))[-1]

    def row_template(self, out):
        """The rows of `lines` for a sweep ``out`` (a `formatter.Template`: the same text)."""
        from ..compiled import formatter as F
        c = self.castor
        fields = [F.Field("", F.FIXED, out["kappa"], 8, 4)]
        fields += [F.Field(" ", F.FIXED, out[k], 10, 6 if k.endswith(".delta") else 4)
                   for k in (f"{c}.delta", f"{c}.F_t", "F_P", "M_prime_P")]
        fields += [F.Field(" ", F.FIXED, out["b_P"], 9, 4, nan=f"{'inf':>9}"), F.Field(" ", F.FIXED, out["M_P"], 9, 4),
                   F.Field("  ", F.TEXT, _branch_codes(out, self.t.castors),
                           texts=tuple(f"{b:<9}" for b in ("leading", "trailing", "mixed"))),
                   _stable_field(out), _warning_count_field(out)]
        return F.Template(fields, "\n")


def _stable_field(out):
    from ..compiled import formatter as F
    return F.Field(" ", F.TEXT, out["stable"], texts=(f"{'no':<6}", f"{'yes':<6}"))


def _warning_count_field(out):
    """How many warnings each point has (its state's, where it is flagged; the table's last column)."""
    from ..compiled import formatter as F
    flags = out["flags"]

    def counts(start, stop):
        n = np.zeros(stop - start)
        flagged = np.flatnonzero(flags[start:stop])
        n[flagged] = [len(w) for w in out.warnings(start + flagged)]
        return n
    return F.Field("  ", F.FIXED, counts, 0, 0)


class _Chair:
    """The chair's CSV columns and table: chair-level, then per castor."""
    chair_columns = ("F_P", "M_prime_P", "M_minus_P", "M_P", "F_rear_lateral", "eigenvalue", "residual")
    castor_columns = ("delta", "z_D", "F_t", "F_l", "F_n", "eigenvalue")

    def __init__(self, t: Target):
        self.t = t
        self.compliant = COMPLIANT_KEYS if t.compliant else ()      # castors that slip or give: alpha, y_D

    def csv(self, out, branch: str, swivel: str) -> tuple:
        """(header, columns, comments) of the CSV file (`output.write_csv`)."""
        names = self.t.castors
        head = [f"kappa [{unit('kappa')}]"] + [f"{k} [{steady_unit(k)}]" for k in self.chair_columns]
        head += [f"{k} [{STEADY_DERIVED.unit(k)}]" for k in ("stable", "flags")]
        data = [out["kappa"]] + [out[k] for k in self.chair_columns] + [out["stable"], out["flags"]]
        for c in names:
            head += [f"{c}.{k} [{steady_unit(k)}]" for k in self.castor_columns]
            head += [f"{c}.{k} [{COMPLIANT_OUT.unit(k)}]" for k in self.compliant]
            head += [f"{c}.trailing [{STEADY_DERIVED.unit('branch')}]"]
            head += [f"{c}.{k} [{STEADY_DERIVED.unit(k)}]" for k in ("stable", "flags")]
            data += [out[f"{c}.{k}"] for k in self.castor_columns + self.compliant]
            data += [out[f"{c}.branch"] == "trailing", out[f"{c}.stable"], out[f"{c}.flags"]]
        swivel_text = "" if swivel == "multibody" else f", swivel={swivel}"
        comments = [f"castor_casadi steady, chair {self.t.name} ({', '.join(names)}), branch={branch} (per castor)"
                    f"{swivel_text}", _B_P_TEXT,
                    "eigenvalue = d delta_dot / d delta per castor (negative: stable), chair-level the largest; "
                    + _FLAGS_TEXT]
        if self.compliant:
            comments.append("castors that slip or give: alpha = slip angle of the contact point's velocity against "
                            "l (rad), y_D = the mount's slide along b2 (m); eigenvalue of such a castor: the "
                            "largest real part of its swivel, tyre and mount eigenvalues (the chair held on its path)")
        comments += [f"{k} = {v!r}" for k, v in self.t.source.values().items()]
        return head, data, comments

    def lines(self, kappa, points):
        names = self.t.castors
        yield f"chair {self.t.name}: castors {', '.join(names)}"
        extra = self.compliant
        yield (f"{'kappa':>8} {'F_P':>10} {'M_prime_P':>10} {'b_P':>9} {'M_P':>9} stable  "
               + " ".join(f"{c + '.delta':>10} {c + '.F_t':>10} " + "".join(f"{c + '.' + k:>12} " for k in extra)
                          + f"{'branch':<8}" for c in names) + "  warnings")
        for k, p in zip(kappa, points):
            b_P = "inf" if p["b_P"] is None else f"{p['b_P']:9.4f}"
            castors = " ".join(f"{c['delta']:10.6f} {c['F_t']:10.4f} " + "".join(f"{c[x]:12.4e} " for x in extra)
                               + f"{c['branch']:<8}" for c in p["castors"])
            yield (f"{k:8.4f} {p['F_P']:10.4f} {p['M_prime_P']:10.4f} {b_P:>9} {p['M_P']:9.4f} "
                   f"{'yes' if p['stable'] else 'no':<6}  {castors}  {len(p['warnings'])}")
        yield _UNITS.replace(" (docs", ", alpha rad, y_D m (docs") if extra else _UNITS

    header, footer = _Thesis.header, _Thesis.footer

    def row_template(self, out):
        """The rows of `lines` for a sweep ``out`` (a `formatter.Template`: the same text)."""
        from ..compiled import formatter as F
        fields = [F.Field("", F.FIXED, out["kappa"], 8, 4), F.Field(" ", F.FIXED, out["F_P"], 10, 4),
                  F.Field(" ", F.FIXED, out["M_prime_P"], 10, 4),
                  F.Field(" ", F.FIXED, out["b_P"], 9, 4, nan=f"{'inf':>9}"), F.Field(" ", F.FIXED, out["M_P"], 9, 4),
                  _stable_field(out)]
        fields[-1].lit = " "
        for i, c in enumerate(self.t.castors):
            branch = F.Field(" ", F.TEXT, None)
            branch.column = _string_codes(out[f"{c}.branch"], branch, lambda b: f"{b:<8}")
            fields += [F.Field("  " if i == 0 else " ", F.FIXED, out[f"{c}.delta"], 10, 6),
                       F.Field(" ", F.FIXED, out[f"{c}.F_t"], 10, 4)]
            fields += [F.Field(" ", F.EXP, out[f"{c}.{k}"], 12, 4) for k in self.compliant]
            fields.append(branch)
        return F.Template(fields + [_warning_count_field(out)], "\n")


def presentation(t: Target):
    """The CSV columns and table of target ``t``: the thesis's for thesis Parameters and thesis-shaped
    chairs (as they were before the thesis chair became a chair like any other), else the chair's."""
    if t.thesis or not (t.compliant or t.source.thesis_shape_problem()):
        return _Thesis(t)
    return _Chair(t)
