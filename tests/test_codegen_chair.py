"""Generated C of a chair (`castor-casadi codegen --chair NAME`, codegen.chair_targets.chair_target).

The four_wheel chair's kit is written once and its C compiled once (module fixtures; strict C99):
- the header's index macros are the chair model's layouts (p, q, lambda, the free mode's lambda count);
- every exported function, called through its compiled C (casadi.external), equals the chair model's
  CasADi Function at seeded random inputs to 1e-12 relative to the largest value;
- the embedding API (through ctypes): identity, parameters by name, the per-castor ranges, the projection;
- the chair steady state in C (four_wheel_steady) equals castor_casadi.steady to 1e-12, statuses;
- symbols are prefixed: the thesis C and the four_wheel C link into one program and both run;
- the example builds and runs, and its EoM set equals the Python package's at its projected state;
- a bad --chair (unknown name, unusable C name) is refused with one line and writes nothing;
  generated/ (the thesis C) is untouched by a chair's generation.
"""
from __future__ import annotations

import ctypes
import re
import shutil
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from codegen.generate import functions, generate, text_digest
from codegen.chair_targets import CodegenError, c_prefix, chair_target

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]
GEN = ROOT / "generated"
GCC = shutil.which("gcc")
needs_gcc = pytest.mark.skipif(GCC is None, reason="gcc not found: the generated C cannot be compiled")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CHAIR = "four_wheel"
RTOL = 1e-12


@pytest.fixture(scope="module")
def target():
    return chair_target(CHAIR)


@pytest.fixture(scope="module")
def kit(tmp_path_factory, target):
    """The four_wheel kit written into a fresh folder (generated/ left alone)."""
    out = tmp_path_factory.mktemp("four_wheel")
    before = {p.name: p.read_bytes() for p in GEN.iterdir() if p.is_file()}
    paths = generate(out, CHAIR)
    assert {p.name: p.read_bytes() for p in GEN.iterdir() if p.is_file()} == before
    assert {p.name for p in paths} == {"four_wheel_model.c", "four_wheel_model.h", "CMakeLists.txt", "Makefile",
                                       "four_wheel_modelConfig.cmake.in", "four_wheel_model.pc.in", "example.c",
                                       "bench.c"}
    return out


@pytest.fixture(scope="module")
def compiled(kit):
    """four_wheel_model.c compiled once (strict C99, -O1, position-independent), and as a shared library."""
    if GCC is None:
        pytest.skip("gcc not found")
    obj, so = kit / "four_wheel_model.o", kit / "libfour_wheel_model.so"
    build = subprocess.run([GCC, *STRICT, "-O1", "-fPIC", "-c", str(kit / "four_wheel_model.c"), "-o", str(obj)],
                           capture_output=True, text=True)
    assert build.returncode == 0 and build.stderr == "", build.stderr[-3000:]
    link = subprocess.run([GCC, "-shared", str(obj), "-o", str(so), "-lm"], capture_output=True, text=True)
    assert link.returncode == 0, link.stderr
    return obj, so


def _header(kit) -> str:
    return (kit / "four_wheel_model.h").read_text()


def test_header_macros_are_the_chair_models_layouts(kit, target):
    from castor_casadi.chair import load_chair
    from castor_casadi.model import chair_model
    chair = load_chair(CHAIR)
    m, mf = (chair_model(chair.structure, caregiver=mode) for mode in ("constraint", "free"))
    defines = dict(re.findall(r"^#define (FOUR_WHEEL_\w+) (-?\d+)\b", _header(kit), re.M))
    for group, key in (("P", "p"), ("Q", "q"), ("LAMBDA", "lambda")):
        names = m.layouts[key].names
        assert int(defines[f"FOUR_WHEEL_N_{group}"]) == len(names), group
        indexed = {k: int(v) for k, v in defines.items() if k.startswith(f"FOUR_WHEEL_{group}_")}
        assert indexed == {f"FOUR_WHEEL_{group}_{re.sub('[^A-Z0-9]+', '_', n.upper())}": i
                           for i, n in enumerate(names)}, group
    assert int(defines["FOUR_WHEEL_FREE_N_LAMBDA"]) == len(mf.layouts["lambda"])
    # the names of CHAIRS.md: castor entries carry the castor's name
    assert int(defines["FOUR_WHEEL_Q_DELTA_F1"]) == m.layouts["q"].index(m.name("delta", "f1"))
    assert int(defines["FOUR_WHEEL_P_F1_PHI_X"]) == m.layouts["p"].index("f1.phi_x")
    # units from the layout
    line = next(x for x in _header(kit).splitlines() if x.startswith("#define FOUR_WHEEL_P_F1_PHI_X "))
    assert line.endswith("/* f1.phi_x [rad] */"), line
    # nothing of the thesis C's names is left (the package name castor_casadi aside)
    assert not re.search(r"\b(CASTOR_|castor_(?!casadi)|castor::)", _header(kit))


def _random_inputs(rng, f: ca.Function, p0):
    out = []
    for i in range(f.n_in()):
        n = f.sparsity_in(i).numel()
        if f.name_in(i) == "p":
            out.append(p0 * (1 + 0.05 * rng.uniform(-1, 1, n)))
        else:
            out.append(rng.uniform(-0.3, 0.3, n))
    return out


@needs_gcc
def test_compiled_chair_c_equals_the_casadi_functions(compiled, target):
    """Every exported function through its compiled C = the chair model's Function in the VM, 1e-12."""
    from castor_casadi.chair import load_chair
    _, so = compiled
    p0 = load_chair(CHAIR).to_vector()
    rng = np.random.default_rng(20261215)
    funs = functions(target)
    assert {"four_wheel_eom_set", "four_wheel_M_bar", "four_wheel_f", "four_wheel_C", "four_wheel_C_q",
            "four_wheel_Cqq_qd", "four_wheel_rhs"} <= {f.name() for f in funs}
    for f in funs:
        c = ca.external(f.name(), str(so))
        for _ in range(5 if f.name() == "four_wheel_eom_set" else 2):
            x = _random_inputs(rng, f, p0)
            want, got = f(*x), c(*x)
            want, got = (want, got) if isinstance(want, tuple) else ((want,), (got,))
            for j, (a, b) in enumerate(zip(got, want)):
                a, b = np.asarray(a.full()), np.asarray(b.full())
                scale = max(1.0, np.abs(b).max())
                assert np.abs(a - b).max() <= RTOL * scale, (f.name(), f.name_out(j))


@needs_gcc
def test_embedding_api_of_the_chair(compiled, kit, target):
    from castor_casadi.chair import load_chair
    from castor_casadi.model import chair_model
    _, so = compiled
    lib = ctypes.CDLL(str(so))
    lib.four_wheel_model_id.restype = ctypes.c_char_p
    digest = re.search(r'#define FOUR_WHEEL_MODEL_TEXT_SHA256 "([0-9a-f]{64})"', _header(kit)).group(1)
    assert lib.four_wheel_model_id().decode() == digest
    assert text_digest((kit / "four_wheel_model.c").read_text(), _header(kit)) == digest
    chair = load_chair(CHAIR)
    m = chair_model(chair.structure)
    lay = m.layouts["p"]
    lib.four_wheel_p_index.argtypes = [ctypes.c_char_p]
    lib.four_wheel_p_unit.restype = ctypes.c_char_p
    for name in ("f1.phi_x", "f2.r_w", "kappa", "m_wc"):
        i = lib.four_wheel_p_index(name.encode())
        assert i == lay.index(name) and lib.four_wheel_p_unit(i).decode() == lay.unit(name)
    assert lib.four_wheel_p_index(b"phi_x") == -1           # two castors: only NAME.PARAM
    P = ctypes.c_double * len(lay)
    p = P(*chair.to_vector())
    assert lib.four_wheel_p_check(p) == -1
    bad = chair.to_vector()
    bad[lay.index("f2.r_c")] = bad[lay.index("f2.r_w")]      # the torus needs r_c < r_w, per castor
    assert lib.four_wheel_p_check(P(*bad)) == lay.index("f2.r_c")
    bad = chair.to_vector()
    bad[lay.index("f1.r_w")] = 0.0
    assert lib.four_wheel_p_check(P(*bad)) == lay.index("f1.r_w")
    # the projection from the chair's initial state: converged, and on the constraints
    q0, qd0 = (np.asarray(v).ravel() for v in m["initial_guess"](chair.to_vector()))
    Q = ctypes.c_double * q0.size
    q, qd, r = Q(*q0), Q(*qd0), ctypes.c_double()
    assert lib.four_wheel_project(q, qd, p, ctypes.byref(r)) == 0          # FOUR_WHEEL_OK
    assert r.value <= 1e-13 * max(1.0, np.abs(np.array(qd)).max())
    assert float(m["violation"](np.array(q), np.array(qd), chair.to_vector())) <= 1e-12
    nan = P(*chair.to_vector())
    nan[0] = float("nan")
    assert lib.four_wheel_project(Q(*q0), Q(*qd0), nan, ctypes.byref(r)) == 2   # NONFINITE_INPUT


@needs_gcc
def test_chair_steady_state_in_c_equals_chair_steady(compiled, kit):
    """four_wheel_steady (the chair steady state's Newton in C, with a status) = castor_casadi.steady
    on the same branches (the same Functions: 1e-12 relative); its edges give the documented statuses."""
    from castor_casadi.chair import load_chair
    from castor_casadi.steady import solve
    from castor_casadi.steady.kernels import equations
    from castor_casadi.model import chair_model
    lib = ctypes.CDLL(str(compiled[1]))
    chair = load_chair(CHAIR)
    m = chair_model(chair.structure)
    lay, out_layout = m.layouts["p"], equations(m).out_layout
    defines = dict(re.findall(r"^#define (FOUR_WHEEL_\w+) (-?\d+)\b", _header(kit), re.M))
    assert int(defines["FOUR_WHEEL_N_OUT"]) == len(out_layout) and int(defines["FOUR_WHEEL_N_CASTOR"]) == 2
    assert int(defines["FOUR_WHEEL_OUT_F2_STABILITY"]) == out_layout.index("f2.stability")
    P, B, O = ctypes.c_double * len(lay), ctypes.c_double * 2, ctypes.c_double * len(out_layout)
    r = ctypes.c_double()
    for kappa, branch, signs in ((0.5, "trailing", (1, 1)), (-0.3, "trailing", (1, 1)), (0.5, "leading", (-1, -1))):
        p = chair.to_vector()
        p[lay.index("kappa")] = kappa
        out = O()
        assert lib.four_wheel_steady(P(*p), B(*signs), out, ctypes.byref(r)) == 0           # FOUR_WHEEL_OK
        assert r.value <= 1e-10 and r.value == out[out_layout.index("residual")]
        want = solve(chair, kappa=kappa, branch=branch)
        got = dict(zip(out_layout.names, out))
        for name, value in [("F_P", want.F_P), ("M_prime_P", want.M_prime_P)] + \
                [(f"{c.name}.{k}", getattr(c, k)) for c in want.castors for k in ("delta", "F_t", "F_n")]:
            assert abs(got[name] - value) <= RTOL * max(1.0, abs(value)), (kappa, name)
    p = chair.to_vector()
    bad = P(*p)
    bad[lay.index("f1.phi_x")] = float("nan")
    out = O()
    assert lib.four_wheel_steady(bad, B(1, 1), out, ctypes.byref(r)) == 2                   # NONFINITE_INPUT
    assert np.isnan(r.value) and np.all(np.isnan(np.array(out)))
    assert lib.four_wheel_steady(P(*p), B(1, 0), out, ctypes.byref(r)) == 4                 # INVALID_INPUT
    p[lay.index("v_wc")] = 0.0
    assert lib.four_wheel_steady(P(*p), B(1, 1), out, ctypes.byref(r)) == 4


@needs_gcc
def test_thesis_and_chair_c_link_into_one_program(compiled, kit, tmp_path):
    obj, _ = compiled
    thesis = tmp_path / "castor_model.o"
    build = subprocess.run([GCC, "-std=c99", "-O0", "-c", str(GEN / "castor_model.c"), "-o", str(thesis)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-2000:]
    nm = shutil.which("nm")
    if nm:
        def defined(o):
            out = subprocess.run([nm, "-g", "--defined-only", str(o)], capture_output=True, text=True).stdout
            return {line.split()[-1] for line in out.splitlines() if line.strip()}
        ours, theirs = defined(obj), defined(thesis)
        assert ours and all(s.startswith("four_wheel_") for s in ours), sorted(ours)[:5]
        assert all(s.startswith("castor_") for s in theirs) and not ours & theirs
    main = tmp_path / "both.c"
    main.write_text("""#include <stdio.h>
#include <string.h>
#include "castor_model.h"
#include "four_wheel_model.h"
int main(void) {
  double p1[CASTOR_N_P] = CASTOR_P_DEFAULT_HARD, p2[FOUR_WHEEL_N_P] = FOUR_WHEEL_P_DEFAULT_HARD;
  double q1[CASTOR_N_Q] = {0}, qd1[CASTOR_N_Q] = {0}, q2[FOUR_WHEEL_N_Q] = {0}, qd2[FOUR_WHEEL_N_Q] = {0};
  double r1 = 0, r2 = 0;
  int s1, s2;
  q1[CASTOR_Q_Z_D] = -p1[CASTOR_P_R_W] - p1[CASTOR_P_L_DF];
  q2[FOUR_WHEEL_Q_Z_D_F1] = -p2[FOUR_WHEEL_P_F1_R_W] - p2[FOUR_WHEEL_P_F1_L_DF];
  q2[FOUR_WHEEL_Q_Z_D_F2] = -p2[FOUR_WHEEL_P_F2_R_W] - p2[FOUR_WHEEL_P_F2_L_DF];
  s1 = castor_project(q1, qd1, p1, &r1);
  s2 = four_wheel_project(q2, qd2, p2, &r2);
  printf("%d %d %d %d\\n", strcmp(castor_model_id(), CASTOR_MODEL_ID), strcmp(four_wheel_model_id(),
         FOUR_WHEEL_MODEL_ID), s1, s2);
  return 0;
}
""")
    exe = tmp_path / "both"
    link = subprocess.run([GCC, *STRICT, f"-I{GEN}", f"-I{kit}", str(main), str(thesis), str(obj), "-o", str(exe),
                           "-lm"], capture_output=True, text=True)
    assert link.returncode == 0, link.stderr[-3000:]
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.split() == ["0", "0", "0", "0"], (run.stdout, run.stderr)


@needs_gcc
def test_chair_example_runs_and_matches_python(compiled, kit):
    from castor_casadi.chair import load_chair
    from castor_casadi.model import chair_model
    obj, _ = compiled
    exe = kit / "example"
    build = subprocess.run([GCC, *STRICT, "-O1", str(kit / "example.c"), str(obj), "-o", str(exe), "-lm"],
                           capture_output=True, text=True, cwd=kit)
    assert build.returncode == 0 and build.stderr == "", build.stderr[-3000:]
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    lines = {x.split()[0]: np.array([float(v) for v in x.split()[1:]]) for x in run.stdout.splitlines()
             if not x.startswith("sha256")}
    chair = load_chair(CHAIR)
    m = chair_model(chair.structure)
    lay = m.layouts["p"]
    p = chair.to_vector()
    p[lay.index("kappa")] = 0.5
    assert np.array_equal(lines["p"], p)                               # the initialiser, exactly
    from castor_casadi.steady.kernels import equations
    out_layout = equations(m).out_layout
    assert lines["steady_outputs"][out_layout.index("residual")] <= 1e-10   # castor_steady returned OK
    q, qd = lines["q0"], lines["qd0"]
    assert lines["project_residual"][0] <= 1e-13 * max(1.0, np.abs(qd).max())
    for key, (name, out) in {"eom_set_f": ("eom_set", 2), "rhs_qdd": ("rhs", 0), "rhs_lam": ("rhs", 1),
                             "C": ("C", 0)}.items():
        want = np.asarray(m[name](q, qd, p)[out] if m[name].n_out() > 1 else m[name](q, qd, p)).ravel()
        assert np.abs(lines[key] - want).max() <= RTOL * max(1.0, np.abs(want).max()), key
    M = lines["eom_set_M_bar"]
    want = np.asarray(m["M_bar"](q, p))
    assert np.abs(M[2:].reshape(M[:2].astype(int)) - want).max() <= RTOL * max(1.0, np.abs(want).max())


def test_springs_mode_chair_header_follows_its_models(tmp_path):
    """spring_castor (load mode springs: heave, pitch, roll and the wheels' sliders in q): its header's
    macros are its model's and its steady state's layouts (not compiled here: minutes on a loaded machine)."""
    from castor_casadi.chair import load_chair
    from castor_casadi.steady.kernels import equations
    from castor_casadi.model import chair_model
    generate(tmp_path, "spring_castor")
    header = (tmp_path / "spring_castor_model.h").read_text()
    defines = {k: int(v) for k, v in re.findall(r"^#define (SPRING_CASTOR_\w+) (-?\d+)\b", header, re.M)}
    m = chair_model(load_chair("spring_castor").structure)
    eq = equations(m)
    assert defines["SPRING_CASTOR_N_Q"] == len(m.layouts["q"]) and defines["SPRING_CASTOR_Q_Z_B"] == \
        m.layouts["q"].index("z_B")
    assert defines["SPRING_CASTOR_N_P"] == len(m.layouts["p"]) and defines["SPRING_CASTOR_P_F3_K"] == \
        m.layouts["p"].index("f3.k")
    assert (defines["SPRING_CASTOR_N_W"], defines["SPRING_CASTOR_N_R"], defines["SPRING_CASTOR_N_OUT"]) == \
        (eq.w.numel(), eq.residual.numel(), len(eq.out_layout))
    assert defines["SPRING_CASTOR_W_Z_B"] == 3 * len(m.castors) + eq.free.index("z_B")
    assert "spring_castor_steady(const casadi_real* p, const casadi_real* branch" in header


def test_bad_chair_is_refused_in_one_line(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "castor_casadi", "codegen", "--chair", "no_such_chair", "--out",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert done.stderr.startswith("castor-casadi codegen: error:") and "no_such_chair" in done.stderr
    assert not out.exists()


def test_chair_names_become_c_prefixes():
    assert c_prefix("four_wheel") == "four_wheel" and c_prefix("My Chair-2") == "my_chair_2"
    for bad in ("castor", "Castor", "casadi", "2wheel", "", "---"):
        with pytest.raises(CodegenError, match="allowed"):
            c_prefix(bad)


def test_a_chair_file_named_castor_is_refused(tmp_path):
    """A chair whose name would give the thesis C's prefix (its symbols would clash) is refused."""
    from castor_casadi.chair import load_chair
    path = tmp_path / "castor.toml"
    load_chair(CHAIR).save_toml(path)
    path.write_text(re.sub(r'(?m)^name = "four_wheel"', 'name = "castor"', path.read_text()))
    done = subprocess.run([sys.executable, "-m", "castor_casadi", "codegen", "--chair", str(path), "--out",
                           str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "castor" in done.stderr and "allowed" in done.stderr
    assert not (tmp_path / "out").exists()
