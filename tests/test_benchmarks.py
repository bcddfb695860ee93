"""`castor-casadi bench --json --quick`: every figure of issues 13 and 23 that --quick measures is there,
finite and positive (the values themselves are benchmarks, never asserted as timings); the figures of cold
runs (a fresh compile cache: warm_simulate_spring_castor_s, cold_simulate_spring_castor_s,
compile_peak_rss_mb) and of the warm main job (main_job_warm_s) are left to the full bench; the six-castor
chair the bench writes is tests/data/six_castor.toml."""
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]
RATIOS = ("sweep_over_kernel", "solve_over_kernel", "integrate_over_solve", "cli_help_over_python",
          "chair_over_thesis", "chair_sweep_point_s", "json_writer_over_solve", "csv_writer_over_solve",
          "warm_steady_six_castor_s", "warm_steady_six_castor_over_thesis_cpu")
TIMES = ("full_set_c_per_state", "kernel_per_point", "sweep_per_point", "solve_steady", "simulate_to_steady",
         "python_pass", "cli_help", "steady_point_process", "optimise_process", "study_all_process",
         "four_wheel_eom_set_s")
GOALS = ("sweep_over_kernel", "sweep_bytes_per_point", "solve_over_kernel", "cli_help_over_python",
         "steady_point_process", "optimise_process", "study_all_process", "simulate_to_steady",
         "peers_slower_than_c", "chair_over_thesis", "four_wheel_eom_set_s", "warm_steady_six_castor_s",
         "warm_steady_six_castor_over_thesis_cpu", "json_writer_over_solve", "csv_writer_over_solve")


def numbers(tree):
    """Every number in a JSON tree (booleans excluded)."""
    if isinstance(tree, dict):
        for v in tree.values():
            yield from numbers(v)
    elif isinstance(tree, list):
        for v in tree:
            yield from numbers(v)
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        yield tree


def test_the_bench_six_castor_chair_is_the_tests():
    from castor_casadi.bench.process import SIX_CASTOR_TOML
    assert SIX_CASTOR_TOML == (ROOT / "tests" / "data" / "six_castor.toml").read_text()


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs a C compiler (gcc)")
def test_bench_json_quick_has_every_figure():
    done = subprocess.run([sys.executable, "-m", "castor_casadi", "bench", "--json", "--quick", "--repeat", "1"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    r = json.loads(done.stdout)                     # stdout is exactly one JSON object
    for key in RATIOS:
        assert r[key] > 0 and math.isfinite(r[key]), key
    for key in TIMES:
        assert r["times"][key] > 0 and math.isfinite(r["times"][key]), key
    # issue 23's goal of the generated C against symengine's LLVM on the same graph, when symengine ran
    same_graph = {"c_over_symengine_llvm_same_graph"} if "symengine_llvm_same_graph" in r["peers_cpu"] else set()
    assert set(GOALS) | same_graph == set(r["goals"]), sorted(r["goals"])
    assert all(isinstance(g["met"], bool) for g in r["goals"].values())
    # peers, CPU time: sympy lambdify on CasADi's graph always runs (sympy is a dependency); every other
    # peer runs or says why not (--quick: the sympy derivation's and PyDy's; symengine without LLVM:
    # symengine_lambda)
    assert "lambdify_same_graph" in r["peers_cpu"]
    for name in ("lambdify_sympy", "symengine_llvm_same_graph", "symengine_llvm_sympy", "pydy_cython_batch",
                 "pydy_cython_batch_sympy"):
        assert {name, name.replace("_llvm", "_lambda")} & (set(r["peers_cpu"]) | set(r["peers_left_out"])), name
    assert all(isinstance(why, str) and why for why in r["peers_left_out"].values())
    m = r["machine"]
    assert m["cores"] >= 1 and m["cpu_model"] and m["cflags"]
    assert r["agreement"]["full_set_c_loop_vs_map"] == 0            # the loop in C is the same C, bit for bit
    assert r["agreement"]["full_set_c_vs_vm"] <= 1e-12
    assert r["agreement"]["four_wheel_eom_set_c_vs_vm"] <= 1e-12       # the chair's C (issue 10)
    values = list(numbers({k: v for k, v in r.items() if k not in ("machine", "agreement")}))
    assert len(values) > 20 and all(math.isfinite(v) and v > 0 for v in values)
