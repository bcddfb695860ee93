"""CasADi's generated C rewritten for the local compile cache: the same statements, compiled faster and run
faster. generated/ stays CasADi's own C; only the libraries of `castor_casadi.compiled.backend.compiled` are built
from this.

A CasADi SX Function becomes one straight-line C function (assignments ``aN=...;``, input reads, output
stores). `rewrite` changes three things in it, and nothing in the arithmetic:

- NULL checks once (`_direct`): CasADi checks an input pointer at every read (``arg[2]? arg[2][5] : 0``)
  and an output pointer at every store; here each pointer is checked once at the top (a NULL input
  reads zeros, a NULL output writes to scratch that is never read: CasADi's convention).
- segments (`_segments`): GCC's register allocation grows about quadratically with the statements of one
  function (spring_castor's 67,000-statement ODE Jacobian took 60 s at -O1, 84 s and 0.6 GB at -O2). A
  function of more than SPLIT_ABOVE statements is cut into segments of SEGMENT statements, each a function
  of its own translation unit: a value computed in one segment and read in a later one passes through an
  array ``v`` on the caller's stack, written once where it is computed and read where it is used. A
  segment compiles in about 0.4 s whatever the function's size, with bounded memory.
- lanes (`_lanes`, with ``lanes=True``: GCC or Clang, whose vector extension it uses): a serial map of a
  straight-line function (CasADi's ``for (i=0; i<N; ++i)`` loop around one call) evaluates LANES of its
  iterations at once, every work variable a vector of LANES doubles, so each operation is one SIMD
  instruction for LANES states; the remaining iterations run the scalar code.

Every rewrite keeps the operations and their order, so the library computes the same bits as CasADi's
own C and its virtual machine (tests/test_compile_c.py; FMA contraction stays off).
"""
from __future__ import annotations

import re

#: a straight-line function with more statements than this is compiled in segments
SPLIT_ABOVE = 6000
#: statements per segment: about 0.1 ms per statement at -O1 and 70 MB of compiler memory (2,500: 0.13 ms;
#: 10,000: 0.09 ms and 90 MB; 20,000: 0.13 ms and 170 MB, measured on the design NLP's Hessian)
SEGMENT = 4000
#: largest input or output (entries) whose NULL check `_direct` hoists (the zeros and the scratch array)
DIRECT_MAX = 4096
#: iterations of a serial map evaluated at once (four doubles: one AVX register)
LANES = 4
#: functions of one or two work variables that a lane evaluates element by element
LANE_FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh",
                  "atanh", "exp", "log", "sqrt", "fabs", "floor", "ceil", "erf", "casadi_sq", "casadi_sign",
                  "log1p", "expm1", "atan2", "pow", "fmin", "fmax", "copysign", "fmod", "casadi_fmin",
                  "casadi_fmax", "casadi_log1p", "casadi_expm1", "casadi_hypot", "hypot")

_HEAD = re.compile(r"^static int (casadi_f\d+)\(const casadi_real\*\* arg, casadi_real\*\* res, "
                   r"casadi_int\* iw, casadi_real\* w, int mem\) \{$")
_ASSIGN = re.compile(r"^  (a\d+)=(.*);$")
_INPUT = re.compile(r"^  (a\d+)=arg\[(\d+)\]\? arg\[\2\]\[(\d+)\] : 0;$")
_OUTPUT = re.compile(r"^  if \(res\[(\d+)\]!=0\) res\[\1\]\[(\d+)\]=(a\d+);$")
_READ = re.compile(r"^  (a\d+)=x\[(\d+)\]\[(\d+)\];$")
_STORE = re.compile(r"^  r\[(\d+)\]\[(\d+)\]=(a\d+);$")
_VAR = re.compile(r"\ba\d+\b")
_NUMBER = re.compile(r"(?<![\w.])(\d+\.\d*(?:e[-+]?\d+)?|\d+e[-+]?\d+)")
_CALL = re.compile(r"\b(\w+)\((a\d+)(?:,(a\d+))?\)")
_PREFIX = re.compile(r"^  #define CASADI_PREFIX\(ID\) \w+ ## ID$")
_CONFIG = "/* Configuration this file was compiled with */"
_LOOP = re.compile(r"^  for \(i=0; i<(\d+); \+\+i\) \{$")
_LOOP_CALL = re.compile(r"^    if \((casadi_f\d+)\(arg1, res1, iw, w, 0\)\) return 1;$")
_STEP = re.compile(r"^    if \((arg1|res1)\[(\d+)\]\) \1\[\2\]\+=(\d+);$")


class _Straight:
    """A straight-line function: declarations, ``(void)`` lines, the `_direct` prologue and statements, and
    the entries read of each input (``sizes_in``) and written of each output (``sizes_out``)."""

    def __init__(self, declarations, voids, prologue, statements, sizes_in, sizes_out):
        self.declarations, self.voids, self.prologue, self.statements = declarations, voids, prologue, statements
        self.sizes_in, self.sizes_out = sizes_in, sizes_out


def rewrite(stem: str, src: str, lanes: bool = False, segment: int | None = None) -> tuple[str, list]:
    """(the main unit, [(segment name, segment unit), ...]) of CasADi-generated C, rewritten as the module
    says (``segment``: statements per segment, default SEGMENT). A source with nothing to rewrite comes back
    unchanged with no segments. ``stem`` names the segments (``STEM_casadi_fN_sK``) and the lane functions."""
    lines = src.split("\n")
    prefix = next((i for i, line in enumerate(lines) if _PREFIX.match(line)), None)
    config = next((i for i, line in enumerate(lines) if line.startswith(_CONFIG)), None)
    if prefix is None or config is None:
        return src, []
    out, units, known, i, changed = [], [], {}, 0, False
    while i < len(lines):
        head = _HEAD.match(lines[i])
        if not head:
            out.append(lines[i])
            i += 1
            continue
        end = lines.index("}", i)
        body = lines[i + 1:end]
        f = _straight_line(body)
        if f is None:
            mapped = _lanes(head.group(1), body, known) if lanes else None
            if mapped is not None:
                if not any(line.startswith("typedef casadi_real castor_lanes") for line in out):
                    out.append(f"typedef casadi_real castor_lanes __attribute__((vector_size({LANES} * "
                               "sizeof(casadi_real))));")
                out += mapped[0] + [lines[i], *mapped[1], "}"]
                changed = True
            else:
                out.extend(lines[i:end + 1])
        elif len(f.statements) <= max(SPLIT_ABOVE, segment or 0):
            known[head.group(1)] = f
            out += [lines[i], *f.declarations, *f.voids, *f.prologue, *f.statements, "  return 0;", "}"]
            changed = True
        else:
            preamble = "\n".join(lines[:config])
            names = []
            for k, text in enumerate(_segments(f.statements, segment or SEGMENT)):
                name = f"{stem}_{head.group(1)}_s{k}"
                names.append(name)
                own = preamble.replace(lines[prefix], f"  #define CASADI_PREFIX(ID) {name}_ ## ID")
                units.append((name, f"{own}\n\nvoid {name}(const casadi_real** x, casadi_real** r, "
                                    f"casadi_real* v) {{\n" + "\n".join(text) + "\n}\n"))
            declared = max(int(v[1:]) for line in f.declarations for v in _VAR.findall(line)) + 1
            out += [f"void {n}(const casadi_real** x, casadi_real** r, casadi_real* v);" for n in names]
            out += [lines[i], f"  casadi_real v[{declared}];", *f.voids, *f.prologue,
                    *(f"  {n}(x, r, v);" for n in names), "  return 0;", "}"]
            changed = True
        i = end + 1
    return ("\n".join(out), units) if changed else (src, [])


def _straight_line(body: list) -> _Straight | None:
    """The function body as `_Straight` when it is straight-line code, else None."""
    declarations = [line for line in body if line.startswith("  casadi_real a")]
    voids = [line for line in body if line.startswith("  (void)")]
    statements = [line for line in body if line not in declarations and line not in voids]
    if not statements or statements[-1] != "  return 0;" or not declarations:
        return None
    return _direct(declarations, voids, statements[:-1])


def _direct(declarations, voids, statements: list) -> _Straight | None:
    """Straight-line code with its inputs and outputs checked for NULL once: ``x[i]`` is input i or zeros,
    ``r[i]`` output i or a scratch array that is never read. None unless every statement is an assignment,
    an input read or an output store, and the arrays stay small."""
    rewritten, sizes_in, sizes_out = [], {}, {}
    for s in statements:
        m = _INPUT.match(s)
        if m:
            i, j = int(m.group(2)), int(m.group(3))
            sizes_in[i] = max(sizes_in.get(i, 0), j + 1)
            rewritten.append(f"  {m.group(1)}=x[{i}][{j}];")
            continue
        m = _OUTPUT.match(s)
        if m:
            i, j = int(m.group(1)), int(m.group(2))
            sizes_out[i] = max(sizes_out.get(i, 0), j + 1)
            rewritten.append(f"  r[{i}][{j}]={m.group(3)};")
            continue
        m = _ASSIGN.match(s)
        if not m or "arg" in m.group(2) or "res" in m.group(2):
            return None
        rewritten.append(s)
    zeros, scratch = max(sizes_in.values(), default=1), max(sizes_out.values(), default=1)
    if max(zeros, scratch) > DIRECT_MAX:
        return None
    n_in, n_out = max(sizes_in, default=-1) + 1, max(sizes_out, default=-1) + 1
    prologue = [f"  static const casadi_real z[{zeros}] = {{0}};", f"  casadi_real s[{scratch}];",
                f"  const casadi_real* x[{max(n_in, 1)}];", f"  casadi_real* r[{max(n_out, 1)}];"]
    prologue += [f"  x[{i}]=arg[{i}] ? arg[{i}] : z;" for i in range(n_in)]
    prologue += [f"  r[{i}]=res[{i}] ? res[{i}] : s;" for i in range(n_out)]
    return _Straight(declarations, voids, prologue, rewritten, sizes_in, sizes_out)


def _segments(statements: list, size: int):
    """The statements cut into segments of ``size``, each rewritten for its own function: a variable read
    before the segment writes it is read from ``v``; a variable a later segment reads is written to
    ``v`` after its last assignment here."""
    parsed = []
    for s in statements:
        m = _ASSIGN.match(s)
        parsed.append((m.group(1), set(_VAR.findall(m.group(2)))) if m else (None, {_STORE.match(s).group(3)}))
    cuts = list(range(0, len(parsed), size)) + [len(parsed)]
    spans = list(zip(cuts[:-1], cuts[1:]))
    written = [{w for w, _ in parsed[a:b] if w} for a, b in spans]
    live_in = []
    for a, b in spans:
        seen, reads = set(), set()
        for w, r in parsed[a:b]:
            reads |= r - seen
            if w:
                seen.add(w)
        live_in.append(reads)
    live_out, needed = [set()] * len(spans), set()
    for k in range(len(spans) - 1, -1, -1):
        live_out[k] = needed & written[k]
        needed = (needed - written[k]) | live_in[k]
    for k, (a, b) in enumerate(spans):
        last = {w: j for j, (w, _) in enumerate(parsed[a:b], a) if w}
        text = ["  casadi_real " + ", ".join(sorted(written[k])) + ";"] if written[k] else []
        seen = set()
        for j in range(a, b):
            w, reads = parsed[j]
            outside = reads - seen
            line = statements[j]
            if outside:
                head, rest = (line[:line.index("=") + 1], line[line.index("=") + 1:]) if w else ("", line)
                line = head + _VAR.sub(lambda m: f"v[{int(m.group(0)[1:])}]" if m.group(0) in outside  # noqa: B023
                                       else m.group(0), rest)
            text.append(line)
            if w:
                seen.add(w)
                if w in live_out[k] and last[w] == j:
                    text.append(f"  v[{int(w[1:])}]={w};")    # int: a leading 0 is octal in C
        yield text


def _lanes(name: str, body: list, known: dict):
    """(lane functions to put before function `name`, its body) with every serial map loop over a known
    straight-line function evaluating LANES iterations at once; None when it has no such loop."""
    before, rewritten, i, found = [], [], 0, 0
    while i < len(body):
        loop = _LOOP.match(body[i])
        call = _LOOP_CALL.match(body[i + 1]) if loop and i + 1 < len(body) else None
        f = known.get(call.group(1)) if call else None
        end = body.index("  }", i) if f is not None else i
        steps = [_STEP.match(line) for line in body[i + 2:end]] if f is not None else []
        lane = _lane_function(f"{name}_lanes{found}", f, steps) if f is not None and all(steps) else None
        if lane is None:
            rewritten.append(body[i])
            i += 1
            continue
        before += lane
        found += 1
        n = loop.group(1)
        rewritten += [f"  for (i=0; i+{LANES}<={n}; i+={LANES}) {{", f"    {name}_lanes{found - 1}(arg1, res1);"]
        rewritten += [f"    if ({m.group(1)}[{m.group(2)}]) {m.group(1)}[{m.group(2)}]+={LANES * int(m.group(3))};"
                      for m in steps]
        rewritten += ["  }", f"  for (; i<{n}; ++i) {{", *body[i + 1:end], "  }"]
        i = end + 1
    return (before, rewritten) if found else None


def _lane_function(name: str, f: _Straight, steps: list):
    """The statements of `f` on vectors of LANES iterations (iteration k reads input i at ``k * stride``),
    or None when a statement is not plain arithmetic of + - * / and LANE_FUNCTIONS."""
    stride = {(m.group(1), int(m.group(2))): int(m.group(3)) for m in steps}
    n_in, n_out = max(f.sizes_in, default=-1) + 1, max(f.sizes_out, default=-1) + 1
    lanes = range(LANES)
    text = [f"static void {name}(const casadi_real** arg, casadi_real** res) {{",
            f"  static const casadi_real z[{max(f.sizes_in.values(), default=1)}] = {{0}};",
            f"  casadi_real s[{max(f.sizes_out.values(), default=1)}];",
            f"  const casadi_real* x[{max(n_in, 1)}];", f"  casadi_real* r[{max(n_out, 1)}];",
            f"  casadi_int t[{max(n_in, 1)}], u[{max(n_out, 1)}];"]
    text += [f"  x[{i}]=arg[{i}] ? arg[{i}] : z; t[{i}]=arg[{i}] ? {stride.get(('arg1', i), 0)} : 0;"
             for i in range(n_in)]
    text += [f"  r[{i}]=res[{i}] ? res[{i}] : s; u[{i}]=res[{i}] ? {stride.get(('res1', i), 0)} : 0;"
             for i in range(n_out)]
    text += [line.replace("  casadi_real a", "  castor_lanes a", 1) for line in f.declarations]
    for s in f.statements:
        m = _READ.match(s)
        if m:
            a, i, j = m.group(1), m.group(2), m.group(3)
            text.append(f"  {a}=(castor_lanes){{" + ", ".join(f"x[{i}][{k}*t[{i}]+{j}]" for k in lanes) + "};")
            continue
        m = _STORE.match(s)
        if m:
            i, j, a = m.groups()
            text.append("  " + " ".join(f"r[{i}][{k}*u[{i}]+{j}]={a}[{k}];" for k in lanes))
            continue
        a, expr = _ASSIGN.match(s).groups()
        calls = _CALL.findall(expr)
        if any(fn not in LANE_FUNCTIONS for fn, _, _ in calls):
            return None
        expr = _CALL.sub(lambda c: "(castor_lanes){" + ", ".join(
            f"{c.group(1)}({c.group(2)}[{k}]" + (f", {c.group(3)}[{k}])" if c.group(3) else ")") for k in lanes)
            + "}", expr)
        expr = _NUMBER.sub(lambda c: "((castor_lanes){" + ", ".join([c.group(1)] * LANES) + "})", expr)
        plain = re.sub(r"\((castor_lanes)\)\{[^{}]*\}", "", expr)
        if re.sub(r"\ba\d+\b|[-+*/() ]", "", plain):          # comparisons, conditionals, ...: not lanes
            return None
        text.append(f"  {a}={expr};")
    return text + ["}"]
