"""The compiled design NLP (design/nlp_cache.py): loaded by structure and model version, the same
optimum bit for bit as the NLP built in the process, and refused or rebuilt when the cache is not sound."""
import json
import os

import pytest

from castor_casadi import backend
from castor_casadi.design import main_job, nlp_cache
from castor_casadi.design import problem as problem_mod

pytestmark = pytest.mark.skipif(backend.compiler() is None, reason="needs a C compiler")

#: a small main job (3 collocation curvatures on one floor): its NLP compiles in seconds
SMALL = dict(surfaces=("hard",), n_band=3, wheel_clearance=None, pareto_points=2, starts=1, stable_from="off",
             stability_points=0, flutter=False)


def _numbers(res) -> str:
    data = res.as_json()
    data.pop("timings")
    for key in ("wall_time",):
        data.pop(key, None)
    for start in data["starts"]:
        start.pop("time")
    return json.dumps(data, sort_keys=True)


def test_compiled_nlp_is_the_built_nlp_bit_for_bit(tmp_path, monkeypatch):
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setenv("CASTOR_CASADI_NLP_COMPILE", "now")          # compile in this run
    monkeypatch.setattr(nlp_cache, "folder", lambda: tmp_path / "cache")
    monkeypatch.setattr(nlp_cache, "COMPILE_FLAGS", ["-O0", "-fPIC", "-shared", "-std=c99"])   # compiles fast
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    built = main_job.design(**SMALL)                              # no cache: built in the process
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    first = main_job.design(**SMALL, nlp_cache=True)             # cold: built, compiled, indexed
    (entry,) = (tmp_path / "cache" / "functions").glob("design_nlp_*.json")
    library = tmp_path / "cache" / json.loads(entry.read_text())["library"]
    assert library.is_file() and library.with_name(library.name + ".sha256").is_file()
    assert not next(iter(problem_mod._CACHE.values())).loaded
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    warm = main_job.design(**SMALL, nlp_cache=True)              # warm: the solver from the library
    assert next(iter(problem_mod._CACHE.values())).loaded
    assert warm.success and _numbers(warm) == _numbers(built) == _numbers(first)

    cut = library.with_name("cut.so")                               # damaged (a new file: the loaded one stays
    cut.write_bytes(library.read_bytes()[:1000])                    # mapped): refused, so built again
    os.replace(cut, library)
    key = next(iter(problem_mod._CACHE))
    assert nlp_cache.load(key, main_job.IPOPT_OPTIONS, problem_mod.SOLVER_NAME) is None

def test_a_cold_run_solves_at_once_and_a_detached_process_compiles_for_the_next(tmp_path, monkeypatch):
    """The default mode: the cold run builds the NLP and returns; the library appears later, written by a
    process of its own (the run does not wait for it), and the next run loads it."""
    import time
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setenv("CASTOR_CASADI_NLP_COMPILE", "background")
    monkeypatch.setattr(nlp_cache, "folder", lambda: tmp_path / "cache")
    monkeypatch.setattr(nlp_cache, "COMPILE_FLAGS", ["-O0", "-fPIC", "-shared", "-std=c99"])
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    cold = main_job.design(**SMALL, nlp_cache=True)
    assert cold.success and not next(iter(problem_mod._CACHE.values())).loaded
    pending = tmp_path / "cache" / "pending"
    assert len(list(pending.glob("*.json"))) == 1                      # handed over, not compiled here
    deadline = time.monotonic() + 300                                  # -O0: seconds idle, minutes loaded
    while list(pending.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not list(pending.iterdir()), "the detached compile did not finish"
    assert len(list((tmp_path / "cache" / "functions").glob("design_nlp_*.json"))) == 1
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    warm = main_job.design(**SMALL, nlp_cache=True)
    assert next(iter(problem_mod._CACHE.values())).loaded and _numbers(warm) == _numbers(cold)


def test_never_compiles_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setenv("CASTOR_CASADI_NLP_COMPILE", "never")
    monkeypatch.setattr(nlp_cache, "folder", lambda: tmp_path / "cache")
    monkeypatch.setattr(problem_mod, "_CACHE", {})
    assert main_job.design(**SMALL, nlp_cache=True).success
    assert not (tmp_path / "cache").exists()


def test_the_entry_belongs_to_one_structure_and_the_vm_backend_ignores_it(tmp_path, monkeypatch):
    monkeypatch.setattr(nlp_cache, "folder", lambda: tmp_path / "cache")
    key, options = ("Geometry", ("phi_x",)), {"ipopt.tol": 1e-10}
    assert nlp_cache.index_path(key, options) != nlp_cache.index_path(("Geometry", ("phi_y",)), options)
    assert nlp_cache.index_path(key, options) != nlp_cache.index_path(key, {"ipopt.tol": 1e-8})
    assert nlp_cache.load(key, options, "x") is None                # nothing there
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    assert not nlp_cache.usable() and nlp_cache.load(key, options, "x") is None
