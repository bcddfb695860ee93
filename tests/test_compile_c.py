"""Compiling generated C for the compile cache (castor_casadi.compiled.compile_c): a huge straight-line function
compiled in segments computes the same bits as compiled whole; a log (stderr piped) gets a line at the
start, one every LOG_EVERY seconds and one at the end; Ctrl-C during a compile ends the compilers and the
command (exit 130, nothing left in the cache). The segment sizes are made small here, so that the
functions (and the compiles) stay small."""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from castor_casadi.compiled import backend, c_rewrite

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not found: nothing is compiled")

#: a random expression graph: every value reads two earlier ones (early values are read late too, so
#: values cross segments), some outputs read values from the start
GRAPH = textwrap.dedent("""
    import casadi as ca
    import numpy as np
    def graph(n_ops, seed=7):
        rng = np.random.default_rng(seed)
        x = ca.SX.sym("x", 8)
        vals = list(ca.vertsplit(x))
        ops = (lambda a, b: a * b + 0.5, lambda a, b: a - 0.3 * b, lambda a, b: ca.sin(a) + b,
               lambda a, b: a / (1.5 + b * b), lambda a, b: ca.sqrt(1 + a * a) - b)
        for i in range(n_ops):
            a, b = (vals[int(rng.integers(len(vals)))] for _ in range(2))
            vals.append(ops[i % len(ops)](a, b))
        out = ca.vertcat(*vals[-12:], *vals[8:14])
        return ca.Function("graph_probe", [x], [out, ca.sum1(out)], {"cse": True})
""")


def _graph(n_ops: int) -> ca.Function:
    scope: dict = {}
    exec(GRAPH, scope)
    return scope["graph"](n_ops)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("CASTOR_CASADI_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setattr(backend, "_memo", {})
    return tmp_path / "cache"


def test_a_function_compiled_in_segments_computes_the_same_bits(cache_dir, monkeypatch):
    f = _graph(1500)
    monkeypatch.setattr(c_rewrite, "SPLIT_ABOVE", 10**9)
    whole = backend.compiled(f)
    monkeypatch.setattr(c_rewrite, "SPLIT_ABOVE", 200)
    monkeypatch.setattr(c_rewrite, "SEGMENT", 60)
    main, segments = c_rewrite.rewrite("graph_probe", backend.c_source(f))
    assert len(segments) >= 10 and "v[" in segments[3][1]          # values cross the segments
    assert not re.search(r"v\[0\d", "".join(s for _, s in segments))     # no octal indices
    monkeypatch.setattr(backend, "_memo", {})
    flags = [*backend.cflags(), "-DSPLIT_PROBE"]                       # another library
    monkeypatch.setattr(backend, "cflags", lambda: flags)
    pieces = backend.compiled(f)
    assert whole.class_name() == pieces.class_name() == "External"
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.uniform(-2, 2, 8)
        a, b, vm = whole(x), pieces(x), f(x)
        for u, v, w in zip(a, b, vm):
            assert np.array_equal(u.full(), v.full())                              # bit for bit
            np.testing.assert_allclose(u.full(), w.full(), rtol=1e-13, atol=1e-13)


PIPED = textwrap.dedent("""
    import sys
    from castor_casadi.compiled import backend, c_rewrite, compile_c
    compile_c.LOG_ABOVE, compile_c.LOG_EVERY = 0.0, 0.25
    backend.compiler = lambda: (sys.argv[1],)
    sys.path.insert(0, sys.argv[2])
    from probe_graph import graph
    g = backend.compiled(graph(300))
    print(g.class_name())
""")


def _slow_compiler(folder: Path, seconds: float) -> Path:
    """A compiler that waits `seconds` before it runs gcc (so that a small compile lasts)."""
    script = folder / "slowcc"
    script.write_text(f"#!/bin/sh\nsleep {seconds}\nexec gcc \"$@\"\n")
    script.chmod(0o755)
    return script


def test_a_log_gets_lines_at_the_start_every_interval_and_at_the_end(tmp_path):
    (tmp_path / "probe_graph.py").write_text(GRAPH)
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(tmp_path / "cache"), CASTOR_CASADI_BACKEND="c",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-c", PIPED, str(_slow_compiler(tmp_path, 0.8)), str(tmp_path)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.split() == ["External"], done.stderr
    lines = done.stderr.splitlines()
    assert re.fullmatch(r"castor_casadi: compiling graph_probe: \d+ kB of C, about [\d.]+ s "
                        r"\(once per model version, cached in .*\)", lines[0]), lines
    progress = lines[1:-1]
    assert len(progress) >= 2 and all(re.fullmatch(r"castor_casadi: compiling graph_probe: \d\d?% after [\d.]+ s, "
                                                    r"about [\d.]+ s left", p) for p in progress), lines
    assert re.fullmatch(r"castor_casadi: compiled graph_probe in \d+\.\d s \(largest compiler \d+ MB\)",
                        lines[-1]), lines
    assert "\r" not in done.stderr                               # no bar in a log


def test_ctrl_c_during_a_compile_ends_the_compilers_and_writes_nothing(tmp_path):
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(tmp_path / "cache"), CASTOR_CASADI_BACKEND="c",
               CC=str(_slow_compiler(tmp_path, 61.25)),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-m", "castor_casadi", "simulate", "--t-end", "0.05", "--no-plot",
                             "--out", str(tmp_path / "out")], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not any(p.endswith(".c") for _, _, files in os.walk(tmp_path / "cache") for p in files):
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.05)
        time.sleep(0.3)                                          # the compilers have started
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130 and err.splitlines()[-1] == "castor-casadi simulate: interrupted", err
    assert not (tmp_path / "out").exists()
    assert not list((tmp_path / "cache").glob("*.so")) and not list((tmp_path / "cache").glob("tmp*"))
    time.sleep(0.2)
    assert not _running("sleep 61.25"), "a compiler outlived the command"


def _running(command: str) -> list:
    """Processes whose command line is `command` (this test's slow compilers wait with an odd duration)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and (entry / "cmdline").read_bytes().replace(b"\0", b" ").strip() == \
                    command.encode():
                found.append(entry.name)
        except OSError:
            pass
    return found


def _plain(f: ca.Function, folder: Path) -> ca.Function:
    """f compiled from CasADi's C as CasADi wrote it (no rewrite), with the portable flags."""
    (folder / f"{f.name()}.c").write_text(backend.c_source(f))
    subprocess.run(["gcc", *backend.CFLAGS, f"{f.name()}.c", "-o", "plain.so", "-lm"], cwd=folder, check=True)
    return ca.external(f.name(), str(folder / "plain.so"))


@pytest.mark.skipif(not backend.native(), reason="SIMD lanes need GCC's or Clang's vector extension")
def test_a_serial_map_in_lanes_computes_the_same_bits_as_casadis_own_c(cache_dir, tmp_path):
    """11 iterations (two passes of four lanes, three scalar), one input shared by all (stride 0): the
    rewritten library equals CasADi's C compiled as written and the VM bit for bit; a NULL input reads
    zeros and a NULL output is not written, in the lanes as in the scalar code."""
    g = _graph(200)
    x, c = ca.SX.sym("x", 8), ca.SX.sym("c", 3)
    out = g(x * c[0] + c[1])
    h = ca.Function("lane_probe", [x, c], [out[0] * c[2], out[1]], {"cse": True})
    m = h.map("lane_probe_map", "serial", 11, [1], [])
    main, segments = c_rewrite.rewrite("lane_probe_map", backend.c_source(m), lanes=True)
    assert "castor_lanes" in main and "_lanes0(arg1, res1);" in main and segments == []
    compiled, plain = backend.compiled(m), _plain(m, tmp_path)
    assert compiled.class_name() == "External"
    rng = np.random.default_rng(11)
    X, C = rng.uniform(-2, 2, (8, 11)), rng.uniform(0.5, 1.5, 3)
    for a, b, v in zip(compiled(X, C), plain(X, C), m(X, C)):
        assert np.array_equal(a.full(), b.full()) and np.array_equal(a.full(), v.full())
    buf, run = compiled.buffer()                      # input 1 and output 1 left NULL
    x_in, y = np.asfortranarray(X).ravel(order="F"), np.full(compiled.nnz_out(0), np.nan)
    buf.set_arg(0, memoryview(x_in))
    buf.set_res(0, memoryview(y))
    run()
    assert np.array_equal(y, m(X, np.zeros(3))[0].full().ravel(order="F"))


def test_the_rewrite_leaves_code_it_does_not_know_as_it_is():
    """A function with a conditional (CasADi's if_else) keeps its scalar map; a source without CasADi's
    preamble comes back unchanged."""
    x = ca.SX.sym("x", 2)
    f = ca.Function("cond_probe", [x], [ca.if_else(x[0] > 0, x[1] * x[0], -x[1])])
    main, _ = c_rewrite.rewrite("cond_probe_map", backend.c_source(f.map("cond_probe_map", "serial", 9, [], [])),
                                lanes=True)
    assert "castor_lanes" not in main
    assert c_rewrite.rewrite("x", "int main(void) { return 0; }\n", lanes=True) == (
        "int main(void) { return 0; }\n", [])
