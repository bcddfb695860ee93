"""The generated model as a package an embedder installs (generated/CMakeLists.txt, castor_model.pc).

One session fixture configures, builds and installs generated/ into a temporary prefix with CMake; then
- a separate CMake project (tests/c/consumer) finds it with find_package(castor_model CONFIG REQUIRED)
  and builds a C program (shared castor::model and static castor::model_static) and a C++ program;
- the same C and C++ programs are built with nothing but pkg-config's --cflags/--libs (shared), and the
  static library with pkg-config --static as the .pc file documents;
each runs, and every number it prints (the steady state from castor_steady, the full EoM set from
castor_eom_set) equals the Python package's to 1e-12 (normwise relative);
- the installed files are where the docs say, the .pc's --libs link the shared library, --static adds -lm;
- a program calling one function, linked against the static library with --gc-sections, keeps that
  function and drops the ones it does not call (nm).
Skipped, with the reason, where cmake, pkg-config or a C/C++ compiler is missing.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from castor_casadi.layout import Q
from castor_casadi.model import model
from castor_casadi.parameters import Parameters
from castor_casadi.steady.thesis import steady_functions

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]
GEN = ROOT / "generated"
CONSUMER = Path(__file__).with_name("c") / "consumer"
CMAKE, PKG_CONFIG = shutil.which("cmake"), shutil.which("pkg-config")
CC, CXX = shutil.which("gcc") or shutil.which("cc"), shutil.which("g++") or shutil.which("c++")
NM, READELF = shutil.which("nm"), shutil.which("readelf")
RTOL = 1e-12
needs_cmake = pytest.mark.skipif(CMAKE is None or CC is None or CXX is None,
                                 reason="cmake or a C/C++ compiler not found: the CMake package cannot be built")
needs_pkg_config = pytest.mark.skipif(PKG_CONFIG is None, reason="pkg-config not found")


def _run(cmd, **kw):
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=300, **kw)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}\n{res.stdout[-2000:]}\n{res.stderr[-3000:]}"
    return res


@pytest.fixture(scope="session")
def prefix(tmp_path_factory):
    """generated/ configured, built (Release) and installed into a temporary prefix, once."""
    if CMAKE is None or CC is None or CXX is None:
        pytest.skip("cmake or a C/C++ compiler not found")
    tmp = tmp_path_factory.mktemp("cmake")
    build, prefix = tmp / "build", tmp / "prefix"
    _run([CMAKE, "-S", GEN, "-B", build, f"-DCMAKE_INSTALL_PREFIX={prefix}", "-DCMAKE_INSTALL_LIBDIR=lib",
          f"-DCMAKE_C_COMPILER={CC}"])
    _run([CMAKE, "--build", build, "--parallel", "2"])
    _run([CMAKE, "--install", build])
    return prefix


@pytest.fixture(scope="session")
def find_package_build(prefix, tmp_path_factory):
    build = tmp_path_factory.mktemp("consumer") / "build"
    _run([CMAKE, "-S", CONSUMER, "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}", f"-DCMAKE_C_COMPILER={CC}",
          f"-DCMAKE_CXX_COMPILER={CXX}"])
    _run([CMAKE, "--build", build, "--parallel", "2"])
    return build


def _pkg(prefix, *args):
    env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / "lib" / "pkgconfig"))
    return _run([PKG_CONFIG, *args, "castor_model"], env=env).stdout.split()


def parse(stdout: str) -> dict:
    out = {}
    for line in stdout.splitlines():
        label, *values = line.split()
        out[label] = values[0] if label == "id" else np.array(values, float)
    return out


def expected() -> dict:
    """What the consumers compute, from the Python package (CasADi's VM)."""
    params = Parameters.table_ii("carpet", phi_x=0.08, phi_y=0.1, r_turn=2)
    p = params.to_vector()
    s = steady_functions()
    w = s["steady_solve_behind"](p).full().ravel()
    q = np.zeros(len(Q))
    q[4:] = w[:2]
    qd = np.array([params.v_wc, 0, params.v_wc * params.kappa, w[2], 0, 0])
    M, Cq, f, cqq = model("constraint")["eom_set"](q, qd, p)
    return {"p": p, "w": w, "out": s["steady_outputs"](w, p).full().ravel(), "M_bar_nz": M.nonzeros(),
            "C_q_nz": Cq.nonzeros(), "f_nz": f.nonzeros(), "Cqq_qd_nz": cqq.nonzeros()}


def _check_output(stdout: str):
    got, want = parse(stdout), expected()
    header = (GEN / "castor_model.h").read_text()
    assert got["id"] == re.search(r'CASTOR_MODEL_TEXT_SHA256 "(\w+)"', header).group(1)
    np.testing.assert_array_equal(got["p"], want["p"])
    for label in ("w", "out", "M_bar_nz", "C_q_nz", "f_nz", "Cqq_qd_nz"):
        a, b = got[label], np.asarray(want[label], float)
        assert a.shape == b.shape, label
        err = np.abs(a - b).max()
        assert err <= RTOL * max(np.abs(b).max(), 1.0), f"{label}: max |C - Python| = {err:.3e}"


def _needed(exe) -> list[str]:
    if READELF is None:
        pytest.skip("readelf not found")
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", _run([READELF, "-d", exe]).stdout)


@needs_cmake
def test_install_layout(prefix):
    for rel in ("include/castor_model.h", "lib/libcastor_model.a", "lib/libcastor_model.so",
                "lib/cmake/castor_model/castor_modelConfig.cmake",
                "lib/cmake/castor_model/castor_modelConfigVersion.cmake",
                "lib/cmake/castor_model/castor_modelTargets.cmake", "lib/pkgconfig/castor_model.pc"):
        assert (prefix / rel).exists(), rel
    assert (prefix / "include" / "castor_model.h").read_bytes() == (GEN / "castor_model.h").read_bytes()
    if NM is not None:                  # the shared library exports the castor_* API only
        exported = re.findall(r" [TDR] (\w+)$", _run([NM, "-D", "--defined-only",
                                                      prefix / "lib" / "libcastor_model.so"]).stdout, re.M)
        assert "castor_steady" in exported and "castor_model_id" in exported
        assert all(s.startswith("castor_") for s in exported), [s for s in exported if not s.startswith("castor_")]
        assert not any(s.startswith("castor_model_sq") for s in exported)   # CasADi's helpers stay hidden


@needs_cmake
@pytest.mark.parametrize("target", ["consumer_c", "consumer_c_static", "consumer_cpp"])
def test_find_package_consumers_match_python(find_package_build, target):
    exe = find_package_build / target
    _check_output(_run([exe]).stdout)
    linked_shared = any(n.startswith("libcastor_model.so") for n in _needed(exe))
    assert linked_shared == (target != "consumer_c_static"), _needed(exe)


@needs_cmake
@needs_pkg_config
def test_pkg_config_flags(prefix, tmp_path):
    libdir = Path(_pkg(prefix, "--variable=libdir")[0]).resolve()
    assert libdir == (prefix / "lib").resolve()
    moved = tmp_path / "moved"                                   # relocatable: relative to the .pc file
    shutil.copytree(prefix, moved, symlinks=True)
    assert Path(_pkg(moved, "--variable=libdir")[0]).resolve() == (moved / "lib").resolve()
    assert _pkg(prefix, "--libs") == [f"-L{_pkg(prefix, '--variable=libdir')[0]}", "-lcastor_model"]
    assert _pkg(prefix, "--static", "--libs")[-2:] == ["-lcastor_model", "-lm"]
    assert Path(_pkg(prefix, "--cflags")[0][2:]).resolve() == (prefix / "include").resolve()


@needs_cmake
@needs_pkg_config
@pytest.mark.parametrize("language", ["c", "c++", "c-static"])
def test_pkg_config_consumers_match_python(prefix, tmp_path, language):
    cflags, libdir = _pkg(prefix, "--cflags"), _pkg(prefix, "--variable=libdir")[0]
    exe = tmp_path / "consumer"
    if language == "c++":
        cmd = [CXX, "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic", CONSUMER / "consumer.cpp", *cflags,
               *_pkg(prefix, "--libs"), f"-Wl,-rpath,{libdir}"]
    elif language == "c":
        cmd = [CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", CONSUMER / "consumer.c", *cflags,
               *_pkg(prefix, "--libs"), f"-Wl,-rpath,{libdir}"]
    else:                               # the static library, as the .pc file's comment says
        libs = [f"-Wl,-Bstatic {x} -Wl,-Bdynamic" if x == "-lcastor_model" else x
                for x in _pkg(prefix, "--static", "--libs")]
        cmd = [CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", CONSUMER / "consumer.c", *cflags,
               *" ".join(libs).split()]
    _run([*cmd, "-o", exe])
    _check_output(_run([exe]).stdout)
    assert any(n.startswith("libcastor_model.so") for n in _needed(exe)) == (language != "c-static")


@needs_cmake
@pytest.mark.skipif(NM is None, reason="nm not found")
def test_gc_sections_drops_what_is_not_called(prefix, tmp_path):
    """The library is compiled with -ffunction-sections -fdata-sections: a program that calls only
    castor_M_bar keeps it and, linked with --gc-sections, loses the steady solver and the rest."""
    src = tmp_path / "one.c"
    src.write_text('#include "castor_model.h"\n'
                   "int main(void) {\n"
                   "  const casadi_real q[CASTOR_N_Q] = {0}, p[CASTOR_N_P] = CASTOR_P_DEFAULT_HARD;\n"
                   "  const casadi_real* arg[castor_M_bar_SZ_ARG];\n"
                   "  casadi_real M[CASTOR_N_Q * CASTOR_N_Q], *res[castor_M_bar_SZ_RES];\n"
                   "  arg[0] = q;\n  arg[1] = p;\n  res[0] = M;\n"
                   "  return castor_M_bar(arg, res, 0, 0, 0) != 0 || M[0] != p[CASTOR_P_M_WC];\n}\n")
    lib = prefix / "lib" / "libcastor_model.a"
    symbols = {}
    for gc in (False, True):
        exe = tmp_path / f"one_{gc}"
        _run([CC, "-std=c99", "-O2", src, f"-I{prefix / 'include'}", lib, "-lm", "-o", exe]
             + (["-Wl,--gc-sections"] if gc else []))
        _run([exe])                     # M_bar[0, 0] is m_wc
        symbols[gc] = set(re.findall(r" [Tt] (\w+)$", _run([NM, exe]).stdout, re.M))
    dropped = {"castor_steady", "castor_steady_point_ahead", "castor_free_rhs", "castor_eom_set", "castor_project"}
    assert "castor_M_bar" in symbols[True] and "castor_M_bar" in symbols[False]
    assert dropped <= symbols[False]                     # without --gc-sections the whole object is linked
    assert not dropped & symbols[True], dropped & symbols[True]
    assert len(symbols[True]) < len(symbols[False]) / 5
