"""Start-up of a `castor-casadi steady` point: the modules it must not import (issue 13, whole-process goal);
a warm `simulate` builds no symbolic model (issue 23).

With a warm cache a steady point loads its compiled kernel by model version
(castor_casadi.compiled.function_cache) and needs neither the symbolic model nor plotting, the optimiser, the
studies, the file writers or the compiler driver. Each of these costs milliseconds of start-up in every
process; the test runs the command in a fresh interpreter and lists what it imported (sys.modules), so a
top-level import that drags one of them in fails here.
Timing itself is measured by `castor-casadi bench`, not here.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from castor_casadi.compiled import backend

ROOT = Path(__file__).resolve().parents[1]

#: modules a single steady point (JSON or table) must not import
NOT_FOR_A_POINT = ("matplotlib", "sympy", "scipy", "tqdm", "subprocess", "castor_casadi.model",
                   "castor_casadi.mechanics.kinematics", "castor_casadi.design", "castor_casadi.studies",
                   "castor_casadi.simulation", "castor_casadi.static", "castor_casadi.output",
                   "castor_casadi.io", "castor_casadi.progress", "castor_casadi.commands.optimise",
                   "castor_casadi.commands.simulate", "castor_casadi.explore", "panel", "bokeh", "tornado")

_PROBE = """
import contextlib, io, json, os, sys
from castor_casadi.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    status = main(sys.argv[1:])
model = sys.modules.get("castor_casadi.model")
print(json.dumps({"status": status, "out": out.getvalue(), "modules": sorted(sys.modules),
                  "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
                  "model_builds": model.builds if model else 0}))
"""


def _imported(*args):
    # warm: a cold cache compiles the kernel, which does need the symbolic model and the compiler
    warm = subprocess.run([sys.executable, "-m", "castor_casadi", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert warm.returncode == 0, warm.stderr
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    done = subprocess.run([sys.executable, "-c", _PROBE, *args], cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.skipif(backend.backend() == "vm" or backend.compiler() is None,
                    reason="without the compiled kernel a point builds the symbolic model (VM backend)")
@pytest.mark.parametrize("args", [("steady", "--json"), ("steady", "--r-turn", "2")])
def test_a_steady_point_imports_only_what_it_uses(args):
    probe = _imported(*args)
    assert probe["status"] == 0
    assert "castor_casadi.steady.kernels" in probe["modules"]          # the probe did run the command
    loaded = [m for m in NOT_FOR_A_POINT
              if m in probe["modules"] or any(n.startswith(m + ".") for n in probe["modules"])]
    assert loaded == [], f"`castor-casadi {' '.join(args)}` imported {loaded}"
    assert probe["blas_threads"] == "1"             # set before numpy and CasADi start their BLAS threads
    if "--json" in args:
        point = json.loads(probe["out"])
        assert point["branch"] == "trailing" and point["residual"] <= 1e-10
    else:
        assert probe["out"].splitlines()[1].split()[0] == f"{1 / 2:8.4f}".strip()


@pytest.mark.skipif(backend.backend() == "vm" or backend.compiler() is None,
                    reason="without the compiled kernel a sweep builds the symbolic model (VM backend)")
def test_a_sweep_loads_its_chunk_kernel_by_model_version():
    probe = _imported("steady", "--curvature", "-1:1:130", "--json")     # two chunks and a partial one
    assert probe["status"] == 0 and len(probe["out"].splitlines()) == 130
    assert "castor_casadi.model" not in probe["modules"]
    assert "castor_casadi.mechanics.kinematics" not in probe["modules"]


@pytest.mark.skipif(backend.backend() == "vm" or backend.compiler() is None,
                    reason="without compiled kernels a simulation builds the symbolic model (VM backend)")
@pytest.mark.parametrize("chair", [(), ("--chair", "four_wheel")], ids=["thesis", "four_wheel"])
def test_a_warm_simulate_builds_no_symbolic_model(tmp_path, chair):
    """The simulator's compiled Functions and layouts are found by chair structure and options
    (simulation_kernels): a warm process neither builds a model (model.builds, counted in Model.__init__)
    nor imports the model module, nor matplotlib with --no-plot."""
    probe = _imported("simulate", *chair, "--t-end", "0.05", "--no-plot", "--out", str(tmp_path / "out"))
    assert probe["status"] == 0 and "castor_casadi.simulation_kernels" in probe["modules"]
    assert probe["model_builds"] == 0
    loaded = [m for m in ("castor_casadi.model", "matplotlib", "sympy", "scipy")
              if m in probe["modules"] or any(n.startswith(m + ".") for n in probe["modules"])]
    assert loaded == [], loaded
    assert (tmp_path / "out" / "simulation.csv").is_file() and not (tmp_path / "out" / "simulation.png").exists()


def test_the_program_ends_without_finalising_only_after_success(tmp_path):
    """`castor-casadi steady` as a program ends with os._exit once its output is flushed
    (cli.end_process): the exit status, stdout and an output file are those of a normal exit; an error
    still ends normally with status 2, and an in-process `main()` returns instead of ending the caller."""
    import castor_casadi.commands.steady as steady_cmd
    from castor_casadi.cli import main

    assert steady_cmd.EXIT_WITHOUT_FINALISING is True
    # an exit handler the interpreter's finalisation would run: skipped on success, run on an error
    probe = ("import atexit, sys; atexit.register(lambda: print('finalised', file=sys.stderr)); "
             "from castor_casadi.cli import main; sys.exit(main())")
    out = tmp_path / "points.csv"
    done = subprocess.run([sys.executable, "-c", probe, "steady", "--curvature", "0:1:3", "--csv", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"wrote {out}\n" and "finalised" not in done.stderr
    assert len([r for r in out.read_text().splitlines() if not r.startswith("#")]) == 1 + 3
    failed = subprocess.run([sys.executable, "-c", probe, "steady", "--r-turn", "0"], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    assert failed.returncode == 2 and failed.stderr.splitlines()[-1] == "finalised"
    assert main(["steady", "--r-turn", "2", "--json"]) == 0          # in-process: returns


@pytest.mark.heavy                                  # (its warm-up run compiles the six castors' kernels when cold)
@pytest.mark.skipif(backend.backend() == "vm" or backend.compiler() is None,
                    reason="without compiled kernels a sweep builds the symbolic model (VM backend)")
def test_a_warm_steady_sweep_of_six_castors_builds_no_symbolic_model():
    """The steady kernels are found by the target's key (its chair structure) and options
    (steady.kernels, function_cache.cached): a warm sweep of a six-castor chair builds no model and
    imports no model module, and prints every row of its table."""
    probe = _imported("steady", "--chair", "tests/data/six_castor.toml", "--curvature", "0:1:130")
    assert probe["status"] == 0 and probe["model_builds"] == 0
    loaded = [m for m in ("castor_casadi.model", "castor_casadi.kinematics", "castor_casadi.dynamics", "sympy")
              if m in probe["modules"] or any(n.startswith(m + ".") for n in probe["modules"])]
    assert loaded == [], loaded
    lines = probe["out"].splitlines()
    assert lines[0] == "chair six_castor: castors f1, f2, f3, f4, f5, f6" and len(lines) == 2 + 130 + 1
    assert lines[2].split()[0] == "0.0000" and lines[-2].split()[0] == "1.0000"


@pytest.mark.skipif(backend.backend() == "vm" or backend.compiler() is None,
                    reason="without the compiled steady kernels a stability run builds the symbolic model (VM backend)")
def test_a_warm_stability_run_builds_no_symbolic_model(tmp_path):
    """The linearisations of hands-off stability and of flutter (the free chair, the chair held on its path;
    realistic castors with tyres that slip and sprung mounts) are found by chair structure and options as
    serialised graphs (stability.linear, function_cache.serialized_set): a warm `stability` run builds no
    model (model.builds) and still finds the flutter speed its sweep brackets."""
    probe = _imported("stability", "--speeds", "0.2:3:8", "--trails", "0.03:0.06:2", "--mass-scales", "1:2:2",
                      "--tyres", "realistic", "--json", "--no-plot", "--out", str(tmp_path / "out"))
    assert probe["status"] == 0 and "castor_casadi.stability.linear" in probe["modules"]
    assert probe["model_builds"] == 0
    assert "castor_casadi.model" not in probe["modules"]
    result = json.loads(probe["out"])
    assert result["tyres"] == "realistic" and result["flutter_speeds"], sorted(result)
