"""Generated C (codegen/, generated/) and the compiled backend.

- generated/castor_model.c compiles as strict C99 (-Wall -Wextra -Werror -pedantic) and holds no dynamic
  memory and no mutable static data;
- generated/example.c builds (Makefile, and with AddressSanitizer + UBSan) and runs clean, and every number
  it prints equals the Python package's (the same Functions in CasADi's VM) to 1e-12, normwise relative;
  its fused castor_eom_set equals the four separate functions to 1e-12;
- the embedding API (tests/c/api_cases.c, under AddressSanitizer + UBSan): castor_model_id() is the
  header's CASTOR_MODEL_ID, the parameter initialisers are the Python vectors exactly, the name/unit tables
  and castor_p_check follow parameters.py, castor_steady and castor_project return the right status for
  converged, NaN, inf, zero-radius, unreachable and overflowing inputs, with the residual (NaN kept), and
  their converged results equal Python's (steady_state, Simulator.project) to 1e-12;
- generated/ is up to date: regenerating in a fresh process gives the same bytes (C, header, build files,
  example);
- `backend.compiled` equals the VM at seeded random inputs (rtol = atol = 1e-12), including the
  simulator's compiled ODE;
- `castor-casadi bench --quick` runs and prints its sections (no timing is asserted).
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from castor_casadi.compiled import backend
from castor_casadi.layout import LAMBDA, Q
from castor_casadi.model import model
from castor_casadi.parameters import P_NAMES, ParameterError, Parameters, unit
from castor_casadi.steady.thesis import OUT_NAMES, R_NAMES, W_NAMES, steady_functions
from codegen.generate import BUILD_FILES, text_digest
from codegen.layout import designs
from conftest import exact_casadi, random_design

ROOT = Path(__file__).resolve().parents[1]
GEN = ROOT / "generated"
C_SOURCES = ("castor_model.c", "castor_model.h")
SOURCES = (*C_SOURCES, *BUILD_FILES)
GCC = shutil.which("gcc")
MAKE = shutil.which("make")
needs_gcc = pytest.mark.skipif(GCC is None, reason="gcc not found: the generated C cannot be compiled")
needs_make = pytest.mark.skipif(GCC is None or MAKE is None, reason="gcc or make not found")
RTOL = 1e-12


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _text(name):
    return (GEN / name).read_text()


# --- the files themselves --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """generated/ written again by `python -m codegen` in a fresh process."""
    out = tmp_path_factory.mktemp("regenerated")
    subprocess.run([sys.executable, "-m", "codegen", "--out", str(out)], check=True, cwd=ROOT, env=_env(),
                   capture_output=True, text=True)
    return out


@exact_casadi
def test_generated_is_up_to_date(regenerated):
    for name in SOURCES:
        assert (regenerated / name).read_bytes() == (GEN / name).read_bytes(), \
            f"generated/{name} is stale: run `python -m codegen` (or `castor-casadi codegen`)"


def test_cli_codegen_writes_the_same_files(tmp_path, regenerated, capsys):
    from castor_casadi.cli import main
    assert main(["codegen", "--out", str(tmp_path)]) == 0
    assert "castor_model.h" in capsys.readouterr().out
    for name in SOURCES:
        assert (tmp_path / name).read_bytes() == (regenerated / name).read_bytes(), name


def test_identity_line_and_determinism():
    c_text, h_text = _text("castor_model.c"), _text("castor_model.h")
    first = c_text.splitlines()[0]
    assert h_text.splitlines()[0] == first
    m = re.fullmatch(r"/\* codegen/generate\.py: CasADi [\d.]+, text sha256 ([0-9a-f]{64}) \*/", first)
    assert m, first
    digest = m.group(1)
    # the hash covers both files without their first lines, with the hash written as 64 zeros
    c_body, h_body = c_text.split("\n", 1)[1], h_text.split("\n", 1)[1]
    assert digest not in c_body and h_body.count(digest) == 1
    assert hashlib.sha256((c_body + h_body.replace(digest, "0" * 64)).encode()).hexdigest() == digest
    assert text_digest(c_text, h_text) == digest
    assert f'#define CASTOR_MODEL_TEXT_SHA256 "{digest}"' in h_text
    assert "#define CASTOR_MODEL_SHA256 CASTOR_MODEL_TEXT_SHA256" in h_text
    assert "#define CASTOR_MODEL_ID CASTOR_MODEL_TEXT_SHA256" in h_text
    for text in [c_text, h_text] + [_text(name) for name in BUILD_FILES]:
        assert not re.search(r"\b(19|20)\d\d-\d\d-\d\d\b|\d\d:\d\d:\d\d", text), "timestamp"
        assert not re.search(r"(/home/|/root/|/tmp/|/work/|[A-Z]:\\\\)", text), "absolute path"


def _code(text):
    """C text without comments and string literals."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def test_no_dynamic_memory_and_no_mutable_static_data():
    for name in C_SOURCES:
        code = _code(_text(name))
        assert not re.search(r"\b(malloc|calloc|realloc|free|alloca)\s*\(", code), name
        assert "stdlib.h" not in code, name
        for line in code.splitlines():
            if not re.search(r"\bstatic\b", line):
                continue
            const_data = re.match(r"\s*static\s+const\b", line)
            function = re.match(r"\s*static\s+(inline\s+)?[A-Za-z_][\w\s\*]*\b\w+\s*\([^;=]*\)\s*\{?\s*$", line)
            assert const_data or function, f"{name}: mutable static: {line.strip()}"
    # the example and the timing program follow the same rules
    for name in ("example.c", "bench.c"):
        assert not re.search(r"\b(malloc|calloc|realloc|free)\s*\(", _code(_text(name))), name


def test_all_symbols_are_prefixed():
    code = _code(_text("castor_model.c"))
    exported = re.findall(r"^CASADI_SYMBOL_EXPORT [^(]*?\b(\w+)\(", code, re.M)
    assert exported and all(s.startswith("castor_") for s in exported)
    # non-static file-scope functions (the helpers CasADi defines) go through CASADI_PREFIX
    prefixed = re.findall(r"^#define (casadi_\w+) CASADI_PREFIX\(\w+\)$", code, re.M)
    assert "CASADI_PREFIX(ID) castor_model_ ## ID" in code
    for f in re.findall(r"^casadi_real (casadi_\w+)\(", code, re.M):
        assert f in prefixed, f


def test_header_layouts_match_python():
    defines = dict(re.findall(r"^#define (CASTOR_\w+) (\d+)\b", _text("castor_model.h"), re.M))
    for group, names in (("P", P_NAMES), ("Q", Q.names), ("LAMBDA", LAMBDA["constraint"].names),
                         ("W", W_NAMES), ("R", R_NAMES), ("OUT", OUT_NAMES)):
        assert int(defines[f"CASTOR_N_{group}"]) == len(names), group
        for i, n in enumerate(names):
            assert int(defines[f"CASTOR_{group}_{re.sub('[^A-Z0-9]+', '_', n.upper())}"]) == i, (group, n)
    assert int(defines["CASTOR_FREE_N_LAMBDA"]) == len(LAMBDA["free"])
    assert int(defines["CASTOR_P_PHI_X"]) == P_NAMES.index("phi_x")
    assert int(defines["CASTOR_OUT_F_T"]) == OUT_NAMES.index("F_t")


# --- compiling and running the C ---------------------------------------------------------------------
@pytest.mark.heavy
@needs_gcc
def test_generated_c_compiles_as_strict_c99(tmp_path):
    cmd = [GCC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-c",
           str(GEN / "castor_model.c"), "-o", str(tmp_path / "castor_model.o")]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stderr == ""


SANITIZE = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O0", "-g", "-fno-omit-frame-pointer",
            "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
SANITIZER_ENV = dict(ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1",
                     UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")


@pytest.fixture(scope="module")
def sanitized_model(tmp_path_factory):
    """generated/castor_model.c compiled once with AddressSanitizer and UBSan."""
    if GCC is None:
        pytest.skip("gcc not found")
    obj = tmp_path_factory.mktemp("asan") / "castor_model.o"
    build = subprocess.run([GCC, *SANITIZE, "-c", str(GEN / "castor_model.c"), "-o", str(obj)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-3000:]
    return obj


def _sanitized_run(obj, source):
    exe = obj.parent / Path(source).stem
    build = subprocess.run([GCC, *SANITIZE, f"-I{GEN}", str(source), str(obj), "-o", str(exe), "-lm"],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-3000:]
    return subprocess.run([str(exe)], capture_output=True, text=True, env=dict(os.environ, **SANITIZER_ENV),
                          timeout=120)


@pytest.fixture(scope="module")
def example_run(sanitized_model):
    """generated/example.c linked with the sanitized model, and run."""
    return _sanitized_run(sanitized_model, GEN / "example.c")


@pytest.fixture(scope="module")
def api_run(sanitized_model):
    """tests/c/api_cases.c (the embedding API at its edges) linked with the sanitized model, and run."""
    return _sanitized_run(sanitized_model, Path(__file__).with_name("c") / "api_cases.c")


def parse(stdout: str) -> dict:
    out = {}
    for line in stdout.splitlines():
        label, *values = line.split()
        if label == "sha256":
            out[label] = values[0]
        elif label in ("M_bar", "C_q", "eom_set_M_bar", "eom_set_C_q"):
            r, c = int(values[0]), int(values[1])
            out[label] = np.array(values[2:], float).reshape(r, c)
        else:
            out[label] = np.array(values, float)
    return out


@pytest.mark.heavy
@needs_gcc
def test_example_runs_clean_under_sanitizers(example_run):
    assert example_run.returncode == 0, example_run.stderr[-3000:]
    assert example_run.stderr == "", example_run.stderr[-3000:]
    assert "rk4_10" in example_run.stdout


def _close(label, got, want, scale=None):
    """|got - want| <= 1e-12 * max(|want|_inf, 1): relative to the size of the whole vector or matrix."""
    want = np.asarray(want, float).reshape(np.shape(got))
    scale = max(np.abs(want).max(), 1.0) if scale is None else scale
    err = np.abs(got - want).max()
    assert err <= RTOL * scale, f"{label}: max |C - Python| = {err:.3e} (scale {scale:.3g})"


@pytest.mark.heavy
@needs_gcc
def test_example_numbers_equal_the_python_package(example_run, monkeypatch):
    assert example_run.returncode == 0, example_run.stderr[-2000:]
    got = parse(example_run.stdout)
    assert got["sha256"] == re.search(r'CASTOR_MODEL_TEXT_SHA256 "(\w+)"', _text("castor_model.h")).group(1)
    params = Parameters.table_ii(phi_x=0.1, r_turn=2)
    p = params.to_vector()
    np.testing.assert_array_equal(got["p"], p)            # the example's p is exactly the Table II chair
    s = steady_functions()
    w = s["steady_solve_behind"](p).full().ravel()
    _close("steady_w", got["steady_w"], w)
    _close("steady_outputs", got["steady_outputs"], s["steady_outputs"](w, p).full())
    v, kappa = params.v_wc, params.kappa
    q = np.array([0, 0, 0, 0, w[0], w[1]])
    qd = np.array([v, 0, v * kappa, w[2], 0, 0])
    _close("q_steady", got["q_steady"], q)
    _close("qd_steady", got["qd_steady"], qd)
    m, mf = model("constraint"), model("free")
    _close("M_bar", got["M_bar"], m["M_bar"](q, p).full())
    _close("f", got["f"], m["f"](q, qd, p).full())
    _close("C_q", got["C_q"], m["C_q"](q, p).full())
    _close("Cqq_qd", got["Cqq_qd"], m["Cqq_qd"](q, qd, p).full())
    _close("C", got["C"], m["C"](q, qd, p).full(), scale=1.0)
    qdd, lam = m["rhs"](q, qd, p)
    _close("rhs_qdd", got["rhs_qdd"], qdd.full())
    _close("rhs_lam", got["rhs_lam"], lam.full())
    _close("reactions", got["reactions"], m["reactions"](q, qd, p).full())
    qdd, lam = mf["rhs"](q, qd, p)
    _close("free_rhs_qdd", got["free_rhs_qdd"], qdd.full())
    _close("free_rhs_lam", got["free_rhs_lam"], lam.full())

    # the simulation's projected initial state, then 10 RK4 steps of 1 ms with the VM's rhs
    from castor_casadi.simulation import Simulator
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")      # the projection only; no compile needed
    q0, qd0 = Simulator().initial_state(params)
    _close("q0", got["q0"], q0)
    _close("qd0", got["qd0"], qd0)
    assert got["project_residual"][0] <= 1e-13 * max(1.0, np.abs(qd0).max())

    def deriv(Y):
        return np.concatenate([Y[len(Q):], m["rhs"](Y[:len(Q)], Y[len(Q):], p)[0].full().ravel()])

    Y, h = np.concatenate([q0, qd0]), 1e-3
    for k in range(1, 11):
        k1 = deriv(Y)
        k2 = deriv(Y + 0.5 * h * k1)
        k3 = deriv(Y + 0.5 * h * k2)
        k4 = deriv(Y + h * k3)
        Y = Y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        _close(f"rk4_{k}", got[f"rk4_{k}"], Y)
    _close("rk4_C", got["rk4_C"], m["C"](Y[:len(Q)], Y[len(Q):], p).full(), scale=1.0)


@needs_gcc
def test_fused_eom_set_equals_the_separate_functions(example_run):
    """castor_eom_set (one call, shared subexpressions) = castor_M_bar, _C_q, _f, _Cqq_qd to 1e-12."""
    got = parse(example_run.stdout)
    for name in ("M_bar", "C_q", "f", "Cqq_qd"):
        _close(f"eom_set_{name}", got[f"eom_set_{name}"], got[name])
    f = model("constraint")["eom_set"]
    assert f.name_out() == ["M_bar", "C_q", "f", "Cqq_qd"]
    separate = sum(model("constraint")[n].n_instructions() for n in f.name_out())
    assert f.n_instructions() < separate        # one set of common subexpressions, not four


# --- the embedding API at its edges (tests/c/api_cases.c) ---------------------------------------------
def parse_api(stdout: str) -> dict:
    """{"status": {case: (name, residual)}, "vector": {label: array}, "param": [...], "probe": [...], ...}"""
    out = {"status": {}, "vector": {}, "param": [], "probe": [], "lookup": {}, "p_check": {}}
    for line in stdout.splitlines():
        kind, *rest = line.split()
        if kind == "status":
            out["status"][rest[0]] = (rest[1], float(rest[2]))
        elif kind == "vector":
            out["vector"][rest[0]] = np.array(rest[1:], float)
        elif kind in ("param", "probe"):
            out[kind].append(rest)
        elif kind == "lookup":
            out["lookup"].setdefault(rest[0], []).append(rest[1:])
        elif kind == "p_check":
            out["p_check"][rest[0]] = int(rest[1])
        else:
            out[kind] = rest
    return out


@pytest.fixture(scope="module")
def api(api_run):
    assert api_run.returncode == 0, api_run.stderr[-3000:]
    assert api_run.stderr == "", api_run.stderr[-3000:]          # no sanitizer report
    return parse_api(api_run.stdout)


@needs_gcc
def test_model_id_is_the_headers_identity(api):
    digest = re.search(r'CASTOR_MODEL_TEXT_SHA256 "(\w+)"', _text("castor_model.h")).group(1)
    assert api["id"] == [digest, "1"]


@needs_gcc
def test_parameter_initialisers_and_tables_follow_parameters_py(api):
    for suffix, (surface, changes) in designs().items():
        np.testing.assert_array_equal(api["vector"][f"design_{suffix}"],
                                      Parameters.table_ii(surface, **changes).to_vector(), err_msg=suffix)
    assert designs()["THESIS_DESIGN_HARD"][1] == {"phi_x": 0.05, "phi_y": 0.1}
    assert [row[1] for row in api["param"]] == list(P_NAMES)
    for row in api["param"]:
        i, n, j = int(row[0]), row[1], int(row[-1])
        assert " ".join(row[2:-1]) == unit(n) and j == i == P_NAMES.index(n)
    lookup = api["lookup"]
    assert lookup["unknown"] == [["-1", "-1", "-1"]]         # r_turn is entered as kappa; prefixes; null
    assert lookup["out_of_range"] == [["1", "1", "1"]]
    assert lookup["set"] == [["-1", "-1"]]
    assert " ".join(lookup["description"][0]) == "cant angle"
    assert [" ".join(r) for r in lookup["status"]] == [
        "0 CASTOR_OK", "1 CASTOR_NOT_CONVERGED", "2 CASTOR_NONFINITE_INPUT", "3 CASTOR_NONFINITE_OUTPUT",
        "4 CASTOR_INVALID_INPUT", "5 unknown status"]


def _python_accepts(name: str, value: float) -> bool:
    if name == "kappa":
        return np.isfinite(value)
    try:
        Parameters.table_ii(**{name: value})
    except ParameterError:
        return False
    return True


@needs_gcc
def test_p_check_agrees_with_the_python_validation(api):
    assert len(api["probe"]) == 12 * len(P_NAMES)
    for i, value, result in api["probe"]:
        name, value, result = P_NAMES[int(i)], float(value), int(result)
        assert result in (-1, int(i))
        assert (result == -1) == _python_accepts(name, value), (name, value, result)
    assert api["p_check"] == {"ok": -1, "nan": P_NAMES.index("phi_x"), "r_w_zero": P_NAMES.index("r_w"),
                              "unreachable": -1}


@needs_gcc
def test_steady_status_codes(api):
    st, vec = api["status"], api["vector"]
    ok_tol = 1e-10
    for case in ("steady_ok_behind", "steady_ok_ahead"):
        assert st[case][0] == "CASTOR_OK" and 0 <= st[case][1] <= ok_tol, st[case]
    # the converged roots equal the Python package's (same Functions, CasADi's VM)
    p = Parameters.table_ii("carpet", phi_x=0.05, phi_y=0.1, r_turn=2).to_vector()
    s = steady_functions()
    for geo in ("behind", "ahead"):
        w = s[f"steady_solve_{geo}"](p).full().ravel()
        _close(f"w {geo}", vec[f"steady_ok_{geo}_w"], w)
        _close(f"out {geo}", vec[f"steady_ok_{geo}_out"], s["steady_outputs"](w, p).full().ravel())
        assert vec[f"steady_ok_{geo}_out"][OUT_NAMES.index("residual")] == st[f"steady_ok_{geo}"][1]
    # failures: the status names the failure, the residual is NaN, the outputs are NaN (never stale values)
    expect = {"steady_nan": "CASTOR_NONFINITE_INPUT", "steady_inf": "CASTOR_NONFINITE_INPUT",
              "steady_r_w_zero": "CASTOR_INVALID_INPUT", "steady_v_zero": "CASTOR_INVALID_INPUT",
              "steady_bad_start": "CASTOR_INVALID_INPUT", "steady_unreachable": "CASTOR_NOT_CONVERGED",
              "steady_unreachable_ahead": "CASTOR_NOT_CONVERGED", "steady_null_p": "CASTOR_INVALID_INPUT"}
    for case, status in expect.items():
        assert st[case][0] == status, (case, st[case])
        assert np.isnan(st[case][1]), (case, "the residual of a failure is NaN")
        if case != "steady_null_p":
            assert np.isnan(vec[f"{case}_out"][OUT_NAMES.index("residual")]), case
        if status != "CASTOR_NOT_CONVERGED" and case != "steady_null_p":
            assert np.isnan(vec[f"{case}_w"]).all() and np.isnan(vec[f"{case}_out"]).all(), case
    # unreachable: Python's steady solve diverges too (Newton leaves the reals)
    bad = Parameters.table_ii(a_f1=0.03, r_turn=0.01).to_vector()
    assert not np.isfinite(s["steady_solve_behind"](bad).full()).all()
    assert st["steady_null_outputs"][0] == "CASTOR_OK"
    assert api["raw_residual_with_nan"] == ["nan"]             # the generated norm keeps NaN


@needs_gcc
def test_project_status_codes_and_python_agreement(api, monkeypatch):
    from castor_casadi.simulation import Simulator
    st, vec = api["status"], api["vector"]
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    params = Parameters.table_ii(phi_x=0.1, phi_y=0.05, r_turn=2)
    p = params.to_vector()
    for case, caregiver in (("project_ok", "constraint"), ("free_project_ok", "free")):
        sim = Simulator(caregiver)
        q, qd = sim.initial_state(params)
        assert st[case][0] == "CASTOR_OK", st[case]
        _close(f"{case} q", vec[f"{case}_q"], q)
        _close(f"{case} qd", vec[f"{case}_qd"], qd)
        assert st[case][1] == pytest.approx(sim.violation(vec[f"{case}_q"], vec[f"{case}_qd"], p), abs=1e-15)
        assert st[case][1] <= 1e-13 * max(1.0, np.abs(qd).max())
    q0 = np.zeros(len(Q))
    q0[Q.index("z_D")] = -params.r_w - params.L_df
    for case, status in (("project_nan", "CASTOR_NONFINITE_INPUT"), ("project_inf", "CASTOR_NONFINITE_INPUT"),
                         ("project_nan_p", "CASTOR_NONFINITE_INPUT"), ("project_r_w_zero", "CASTOR_INVALID_INPUT"),
                         ("project_null", "CASTOR_INVALID_INPUT")):
        assert st[case][0] == status and np.isnan(st[case][1]), (case, st[case])
    for case in ("project_inf", "project_nan_p", "project_r_w_zero"):      # the state is left unchanged
        np.testing.assert_array_equal(vec[f"{case}_q"], q0, err_msg=case)
    assert st["project_overflow"][0] == "CASTOR_NOT_CONVERGED" and st["project_overflow"][1] > 1


@pytest.mark.heavy
@needs_make
def test_makefile_builds_library_and_example(tmp_path, example_run):
    build = tmp_path / "build"
    res = subprocess.run([MAKE, "-s", "--no-print-directory", "-C", str(GEN), f"BUILD={build}", "CC=gcc",
                          "CFLAGS=-std=c99 -O0 -Wall -Wextra -Werror -pedantic", "run", f"{build}/bench"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    assert (build / "libcastor_model.a").exists() and (build / "example").exists()
    assert (build / "bench").exists()           # built (strict C99), not run: timing is not a test
    ours, sanitized = parse(res.stdout), parse(example_run.stdout)
    for label, value in sanitized.items():
        if label != "sha256":
            _close(label, ours[label], value, scale=1.0 if label in ("C", "rk4_C") else None)


# --- the compiled backend ----------------------------------------------------------------------------
def _random_inputs(rng, f: ca.Function):
    values = []
    for i in range(f.n_in()):
        name, n = f.name_in(i), f.nnz_in(i)
        if name == "p":
            values.append(random_design(rng).to_vector())
        elif name == "q":
            values.append(np.array([rng.normal(), rng.normal(), rng.uniform(-3, 3), rng.uniform(-3, 3),
                                    rng.uniform(-3, 3), rng.uniform(-0.35, -0.2)]))
        elif name == "w":                   # near a steady root: delta, z_D, theta_dot, lambdas
            values.append(np.concatenate([[rng.uniform(-0.5, 0.5), rng.uniform(-0.3, -0.25),
                                           rng.uniform(-10, 10)], rng.normal(scale=50, size=n - 3)]))
        else:
            values.append(rng.normal(size=n))
    return values


def _assert_same(label, a, b):
    a, b = np.asarray(a.full() if hasattr(a, "full") else a), np.asarray(b.full() if hasattr(b, "full") else b)
    np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL, err_msg=label)


@needs_gcc
def test_compiled_equals_vm(rng, monkeypatch):
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    s = steady_functions()
    functions = [model("constraint")[n] for n in ("M_bar", "C_q", "f", "Cqq_qd", "C", "rhs", "reactions")]
    functions += [model("free")["rhs"], s["steady_residual"], s["steady_jacobian"], s["steady_outputs"],
                  s["steady_point_behind"], s["steady_point_ahead"]]
    for f in functions:
        fc = backend.compiled(f)
        assert fc is not f and fc.class_name() == "External", f.name()
        for _ in range(5):
            args = _random_inputs(rng, f)
            for i, (a, b) in enumerate(zip(fc(*args) if f.n_out() > 1 else [fc(*args)],
                                           f(*args) if f.n_out() > 1 else [f(*args)])):
                _assert_same(f"{f.name()} output {i}", a, b)


@needs_gcc
def test_simulator_kernels_compiled_equal_vm(rng, monkeypatch):
    """The simulator's compiled kernels (simulation_kernels: the ODE, the model's own SX; its Jacobian,
    formulated for the compiler; the outputs; the projections) equal their Functions in the VM (1e-12);
    the Jacobian equals AD through the symbolic solve to rounding (1e-9 relative: a QR solve with A versus
    the symbolic solve); one integration interval agrees with the VM integrator."""
    from castor_casadi import simulation, simulation_kernels
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    sim = simulation.Simulator()
    assert sim.backend == "c"
    built = simulation_kernels.build("vm_check", None, "constraint", "exact", "tmt")
    for short, f in built.functions.items():
        fc = sim.kernels[short]
        assert fc.class_name() == "External", short
        for _ in range(3):
            args = _random_inputs(rng, f)       # the ODE's p is the design's p and the interval length
            args = [a if len(a) == f.nnz_in(i) else np.concatenate([a, [rng.uniform(1e-3, 0.1)]])
                    for i, a in enumerate(args)]
            for i, (a, b) in enumerate(zip(fc.call(args), f.call(args))):
                _assert_same(f"{short} output {i}", a, b)
    m, ext = sim.m, sim.kernels["ode"]
    Y, p = ca.SX.sym("Y", 2 * len(Q)), ca.SX.sym("p", m.p.numel() + 1)
    qdd, _ = m["rhs"](Y[:len(Q)], Y[len(Q):], p[:-1])
    ode = p[-1] * ca.vertcat(Y[len(Q):], qdd)
    ref = ca.Function("ref", [Y, p], [ode, ca.jacobian(ode, Y)])
    for _ in range(5):
        y = np.concatenate(_random_inputs(rng, m["C"])[:2])
        pp = np.concatenate([random_design(rng).to_vector(), [rng.uniform(1e-3, 0.1)]])
        got = ext(0, y, [], pp, [])[0]
        want, J = ref(y, pp)
        _assert_same("ode", got, want)
        jac = ext.jacobian()(0, y, [], pp, [], got, [], [], [])[1].full()
        np.testing.assert_allclose(jac, J.full(), rtol=0, atol=1e-9 * max(1.0, np.abs(J.full()).max()))
    params = Parameters.table_ii(phi_x=0.1, r_turn=2)
    q, qd = sim.initial_state(params)
    x0, P = np.concatenate([q, qd]), np.concatenate([params.to_vector(), [0.01]])
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    vm = simulation.Simulator()
    assert vm.backend == "vm"
    a = sim.integrator(x0=x0, p=P)["xf"].full()
    b = vm.integrator(x0=x0, p=P)["xf"].full()
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_backend_vm_forces_the_virtual_machine(monkeypatch):
    f = model()["M_bar"]
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    assert backend.compiled(f) is f
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "gpu")
    with pytest.raises(ValueError, match="allowed: c, vm"):
        backend.compiled(f)


def test_fallback_notice_appears_once(monkeypatch, capsys):
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setattr(backend, "compiler", lambda: None)
    monkeypatch.setattr(backend, "_noticed", set())
    monkeypatch.setattr(backend, "_memo", {})
    m = model()
    assert backend.compiled(m["M_bar"]) is m["M_bar"]
    assert backend.compiled(m["f"]) is m["f"]
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "virtual machine" in err, err
