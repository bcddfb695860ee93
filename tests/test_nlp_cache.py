"""The compiled design NLP (design/nlp_cache.py): loaded by structure and model version, the same
optimum bit for bit as the NLP built in the process, and refused or rebuilt when the cache is not sound."""
import json
import os

import pytest

from castor_casadi.compiled import backend
from castor_casadi.design import main_job, nlp_cache
from castor_casadi.design import problem as problem_mod

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = [pytest.mark.heavy, pytest.mark.skipif(backend.compiler() is None, reason="needs a C compiler")]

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


# --- the background compile's marker, temporaries and compiler (issue 24) --------------------------------
def _job(cache, command) -> dict:
    return {"target": str(cache / "design_nlp_probe.so"), "index": str(cache / "functions" / "design_nlp_probe.json"),
            "command": command, "entry": {"library": "design_nlp_probe.so", "key": "probe", "meta": {}}}


def _wait(condition, timeout=60.0):
    import time
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="the compiler's supervisor is Linux's (PR_SET_PDEATHSIG)")
def test_a_killed_background_compile_takes_its_compiler_and_the_next_run_clears_it(tmp_path, monkeypatch):
    """The marker records the detached compile's pid; killed (SIGKILL), its compiler dies with it (not an
    orphan that runs on); the next run finds the dead pid, removes the marker and the dead compile's
    temporaries (its build folder) and starts a new compile at once (not after a 15-minute wait)."""
    import signal
    import sys
    psutil = pytest.importorskip("psutil")
    cache = tmp_path / "cache"
    monkeypatch.setattr(nlp_cache, "folder", lambda: cache)
    sleeper = [sys.executable, "-c", "import time; time.sleep(120)"]          # a compiler that takes long
    assert nlp_cache._spawn(_job(cache, sleeper), "int x;\n")
    marker = cache / "pending" / "design_nlp_probe.json"
    started = []
    try:
        _wait(lambda: "pid" in json.loads(marker.read_text()))
        pid = json.loads(marker.read_text())["pid"]
        compile_process = psutil.Process(pid)
        started.append(compile_process)
        _wait(lambda: any(c.cmdline()[:3] == sleeper for c in compile_process.children(recursive=True)))
        compiler = compile_process.children(recursive=True)
        started += compiler
        builds = list(cache.glob(f".build-{pid}-*"))
        assert len(compiler) == 2 and len(builds) == 1                      # the supervisor and the compiler
        assert nlp_cache.pending_state(marker) == "running"
        assert nlp_cache._spawn(_job(cache, sleeper), "int x;\n")            # running: no second compile
        assert compile_process.children(recursive=True) == compiler and json.loads(marker.read_text())["pid"] == pid
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)                                                   # (our child: posix_spawn)
        _wait(lambda: not any(c.is_running() and c.status() != psutil.STATUS_ZOMBIE for c in compiler), 5.0)
    finally:                                                                 # never leave one behind
        for process in started:
            if process.is_running():
                process.kill()
    assert marker.exists() and builds[0].exists() and nlp_cache.pending_state(marker) == "dead"

    ran = tmp_path / "new compile ran"
    quick = [sys.executable, "-c", f"open({str(ran)!r}, 'w').close()"]       # writes no library: fails fast
    assert nlp_cache._spawn(_job(cache, quick), "int x;\n")
    assert not builds[0].exists()                                            # the dead compile's temporaries
    _wait(lambda: ran.exists() and not marker.exists())
    assert list((cache / "pending").iterdir()) == []


def test_a_marker_is_dead_without_its_process(tmp_path):
    import subprocess
    import sys
    import time
    pending = tmp_path / "pending"
    pending.mkdir(mode=0o700)
    marker = pending / "design_nlp_x.json"
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    for pid, state in [(gone.pid, "dead"), (os.getpid(), "dead")]:            # pytest is alive, but no compile
        marker.write_text(json.dumps({"pid": pid}))
        assert nlp_cache.pending_state(marker) == state, pid
    marker.write_text("{}")                                                  # no pid yet: starting up
    assert nlp_cache.pending_state(marker) == "running"
    old = time.time() - nlp_cache.STARTUP_SECONDS - 1
    os.utime(marker, (old, old))
    assert nlp_cache.pending_state(marker) == "dead"
    marker.unlink()
    assert nlp_cache.pending_state(marker) is None
