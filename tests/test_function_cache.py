"""Compiled Functions loaded by model version (castor_casadi.compiled.function_cache): a new process finds the
steady kernel without building the symbolic model, gets the same numbers, and an index entry that does
not check out (wrong library, damaged library, other model version) is never loaded."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from castor_casadi.compiled import backend, function_cache
from castor_casadi.parameters import Parameters
from castor_casadi.steady.kernels import tag
from castor_casadi.steady.thesis import kernel_options, solve_steady

ROOT = Path(__file__).resolve().parents[1]
#: the compiled point kernel of the thesis binding (castor_casadi.steady.kernels)
NAME = f"steady_point_{tag('thesis', kernel_options('multibody'))}"
needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs a C compiler (gcc)")

PROBE = """
import json
from castor_casadi import model
from castor_casadi.parameters import Parameters
from castor_casadi.steady.thesis import solve_steady
s = solve_steady(Parameters.table_ii(phi_x=0.1), 0.5)
print(json.dumps({"built": model.model.cache_info().currsize, "delta": s.delta, "F_P": s.F_P}))
"""


def probe(env=None):
    done = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    """A copy of this model version's steady kernel (library, SHA-256 record, index) in a new cache."""
    solve_steady(Parameters.table_ii(), 0.5)                 # compiled and indexed in the user cache
    index = function_cache.index_path(NAME)
    entry = json.loads(index.read_text())
    cache = tmp_path / "cache"
    (cache / "functions").mkdir(parents=True)
    os.chmod(cache, 0o700)
    os.chmod(cache / "functions", 0o700)
    for name in (entry["library"], entry["library"] + ".sha256"):
        shutil.copy2(index.parent.parent / name, cache / name)
    shutil.copy2(index, cache / "functions" / index.name)
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(cache), PYTHONPATH=str(ROOT))
    return cache, entry, env


@needs_gcc
def test_a_new_process_loads_the_kernel_without_building_the_model(private_cache):
    cache, entry, env = private_cache
    direct = solve_steady(Parameters.table_ii(phi_x=0.1), 0.5)
    got = probe(env)
    assert got["built"] == 0                                  # no symbolic model in that process
    assert (got["delta"], got["F_P"]) == (direct.delta, direct.F_P)   # bit for bit


@needs_gcc
def test_an_index_entry_that_does_not_check_out_is_not_loaded(private_cache):
    cache, entry, env = private_cache
    index = cache / "functions" / function_cache.index_path(NAME).name
    direct = solve_steady(Parameters.table_ii(phi_x=0.1), 0.5)
    # a damaged library (its SHA-256 record no longer matches): the model is built and it is recompiled
    library = cache / entry["library"]
    library.write_bytes(library.read_bytes()[:-16] + b"\0" * 16)
    got = probe(env)
    assert got["built"] == 1 and np.isclose(got["delta"], direct.delta, rtol=0, atol=1e-15)
    # an entry naming a path outside the cache folder is ignored
    index.write_text(json.dumps(dict(entry, library="../" + entry["library"])))
    assert probe(env)["built"] == 1


@needs_gcc
@pytest.mark.parametrize("folder", ["cache", "index"])
def test_an_index_in_a_folder_others_can_write_is_not_loaded(private_cache, folder):
    """The index obeys the compile cache's folder rules: a group/world-writable cache folder, or index
    folder, is refused (as `backend.compiled` refuses it), so no library is loaded by index from it."""
    cache, entry, env = private_cache
    os.chmod(cache if folder == "cache" else cache / "functions", 0o777)
    done = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.splitlines()[-1])["built"] == 1           # not loaded by index
    if folder == "cache":                                     # then compiled() refuses it: VM, one line
        assert "refusing the compile cache" in done.stderr and "world-writable" in done.stderr


def test_model_version_follows_every_source_file(tmp_path, monkeypatch):
    copy = tmp_path / "castor_casadi"
    shutil.copytree(function_cache.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(function_cache, "PACKAGE", copy)
    function_cache.model_version.cache_clear()
    try:
        before = function_cache.model_version()
        (copy / "model.py").write_text((copy / "model.py").read_text() + "\n# changed\n")
        function_cache.model_version.cache_clear()
        assert function_cache.model_version() != before
    finally:
        function_cache.model_version.cache_clear()


def test_build_must_return_the_named_function(monkeypatch):
    import casadi as ca
    monkeypatch.setattr(function_cache, "_loaded", {})
    monkeypatch.setattr(function_cache, "_load", lambda name: None)
    x = ca.SX.sym("x")
    with pytest.raises(ValueError, match="returned 'other'"):
        function_cache.cached("wanted", lambda: ca.Function("other", [x], [x]))
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")                # VM: the built Function itself
    f = ca.Function("wanted", [x], [2 * x])
    assert function_cache.cached("wanted", lambda: f) is f
    assert backend.backend() == "vm"


def _graph_set():
    import casadi as ca
    x = ca.SX.sym("x", 2)
    f = ca.Function("graph_test_f", [x], [ca.sin(x[0]) * x[1] + x[1] ** 2])
    return function_cache.FunctionSet({"f": f}, {"names": ["a", "b"]})


@pytest.mark.parametrize("damage", [None, "truncated", "other version", "world-writable"])
def test_a_serialised_set_is_loaded_only_when_it_checks_out(tmp_path, monkeypatch, damage):
    """function_cache.serialized_set (the linearisations of castor_casadi.stability.linear): a second process
    (here: the cache of loaded sets emptied) finds the graphs and their data without calling build, with
    the same values bit for bit; a truncated file, another model version's entry or an index in a folder
    others can write is not loaded: build runs again."""
    monkeypatch.setenv("CASTOR_CASADI_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(function_cache, "_graphs", {})
    builds = []

    def build():
        builds.append(1)
        return _graph_set()
    first = function_cache.serialized_set("graph_test", build)
    index = function_cache._graph_index("graph_test")
    assert index.is_file() and (index.stat().st_mode & 0o777) == 0o600
    if damage == "truncated":
        index.write_bytes(index.read_bytes()[:-40])
    elif damage == "other version":
        entry = json.loads(index.read_text())
        index.write_text(json.dumps(dict(entry, model_version="0" * 64)))
    elif damage == "world-writable":
        os.chmod(index.parent, 0o777)
    monkeypatch.setattr(function_cache, "_graphs", {})
    again = function_cache.serialized_set("graph_test", build)
    assert len(builds) == (1 if damage is None else 2)
    assert again.meta == {"names": ["a", "b"]}
    x = [0.3, -1.7]
    assert float(again["f"](x)) == float(first["f"](x))
