"""The compiled sweep (chunk loops with the base vector inside, buffer() calls) and the compiled single
point give the results of the previous implementation: sweeps bit for bit, single points to 1e-12 of
CasADi's virtual machine. Also threads, the memory bound and bad options. No timings here (benchmarks)."""
import tracemalloc

import casadi as ca
import numpy as np
import pytest

from castor_casadi.cli import main
from castor_casadi.parameters import P_NAMES, Parameters
from castor_casadi.steady.kernels import CHUNK, default_threads
from castor_casadi.steady.thesis import OUT_NAMES, point_function, solve_steady, steady_functions, sweep

IK, IV = P_NAMES.index("kappa"), P_NAMES.index("v_wc")


def previous_sweep(plist, kappa, v_wc, geo, swivel="multibody"):
    """The reference: the parameter matrix through point_function(geo).map(n) (the former sweep path)."""
    n = len(kappa)
    P = np.column_stack([p.to_vector() for p in plist]) if len(plist) > 1 else \
        np.repeat(plist[0].to_vector()[:, None], n, axis=1)
    P[IK], P[IV] = kappa, v_wc
    return np.array(point_function(geo, swivel).map(n, "thread", 2)(P))


def assert_bit_identical(out, ref, sel=slice(None)):
    for j, name in enumerate(OUT_NAMES):
        assert np.array_equal(out[name][sel], ref[j], equal_nan=True), name


@pytest.mark.parametrize("swivel", ["multibody", "eq23"])
@pytest.mark.parametrize("n", [1, CHUNK - 1, 1000])               # partial chunk, several chunks + a rest
def test_curvature_sweep_is_bit_identical_to_the_previous_path(n, swivel):
    P = Parameters.table_ii("carpet", phi_x=0.12, phi_y=0.05, sigma=0.03)
    k = np.linspace(-1.5, 1.5, n)
    for branch, geo in (("trailing", "behind"), ("leading", "ahead")):
        out = sweep(P, kappa=k, branch=branch, swivel=swivel)
        assert_bit_identical(out, previous_sweep([P], k, P.v_wc, geo, swivel))


def test_speed_and_design_sweeps_are_bit_identical():
    P = Parameters.table_ii(phi_x=0.1, phi_y=-0.05)
    n = 300
    k = np.linspace(-1, 1, n)
    v = np.where(np.arange(n) % 3 == 0, -0.7, 0.9)                 # both directions: both geometric starts
    out = sweep(P, kappa=k, v_wc=v, branch="trailing", chunk=77)   # small progress steps: the slab path
    fwd = v > 0
    ref_b, ref_a = previous_sweep([P], k, v, "behind"), previous_sweep([P], k, v, "ahead")
    assert_bit_identical(out, np.where(fwd, ref_b, ref_a))
    designs = [P.with_(phi_x=x, L_ey=0.01 * x) for x in np.linspace(-0.2, 0.2, n)]
    out = sweep(designs, kappa=0.3, branch="trailing")
    assert_bit_identical(out, previous_sweep(designs, np.full(n, 0.3), P.v_wc, "behind"))
    assert np.array_equal(out["kappa"], np.full(n, 0.3)) and np.array_equal(out["v_wc"], np.full(n, 0.8))


def test_stable_branch_sweep_takes_the_other_root_where_the_first_is_unstable():
    P = Parameters.table_ii(phi_x=0.1)
    k = np.linspace(-1, 1, 50)
    v = np.full(50, 0.8)
    v[::2] = -0.8                           # reverse: the trailing root starts ahead of the stem
    out = sweep(P, kappa=k, v_wc=v)
    assert out["stable"].all() and (out["branch"] == "trailing").all()
    ref = np.where(v > 0, previous_sweep([P], k, v, "behind"), previous_sweep([P], k, v, "ahead"))
    assert_bit_identical(out, ref)


def test_threads_do_not_change_results_and_are_checked():
    P = Parameters.table_ii(phi_x=0.1)
    k = np.linspace(-1, 1, 3 * CHUNK + 5)
    one = sweep(P, kappa=k, threads=1)
    for threads in (2, 3):
        other = sweep(P, kappa=k, threads=threads)
        assert all(np.array_equal(one[n], other[n]) for n in OUT_NAMES)
    assert default_threads() >= 1
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="threads = .*allowed: a whole number >= 1"):
            sweep(P, kappa=k, threads=bad)
    with pytest.raises(ValueError, match="empty"):
        sweep(P, kappa=[])


def test_cli_threads_option(capsys):
    assert main(["steady", "--curvature", "-1:1:5", "--threads", "1", "--json"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 5
    assert main(["steady", "--curvature", "-1:1:5", "--threads", "0"]) == 2
    assert "threads = 0" in capsys.readouterr().err


@pytest.mark.parametrize("design", [dict(phi_x=0.1), dict(phi_x=-0.15, phi_y=0.1, sigma=0.05, L_ey=0.01),
                                    dict(phi_x=0.2, P_f=0.6, b_f1=0.03)])
@pytest.mark.parametrize("kappa, v", [(0.0, 0.8), (0.7, 0.8), (-1.2, -0.6)])
def test_single_point_agrees_with_the_virtual_machine(design, kappa, v):
    """The compiled single point against CasADi's VM evaluating the same symbolic steady point."""
    P = Parameters.table_ii(**design)
    s = solve_steady(P, kappa, v)
    p = P.to_vector()
    p[IK], p[IV] = kappa, v
    vm = np.array(steady_functions()["steady_point_behind" if v > 0 else "steady_point_ahead"](p)).ravel()
    assert isinstance(steady_functions()["steady_point_behind"], ca.Function)
    for name in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "F_P", "M_prime_P", "M_minus_P",
                 "F_rear_lateral", "stability"):
        ref = vm[OUT_NAMES.index(name)]
        assert abs(getattr(s, name) - ref) <= 1e-12 * max(1.0, abs(ref)), name


def test_sweep_memory_beyond_outputs_is_bounded():
    """At most 200 bytes per point beyond the output arrays (numpy allocations, tracemalloc)."""
    P = Parameters.table_ii(phi_x=0.1)
    n = 40_000
    k = np.linspace(-1, 1, n)
    sweep(P, kappa=k[:CHUNK])                       # compile and cache outside the measurement
    tracemalloc.start()
    try:
        out = sweep(P, kappa=k)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    outputs = sum(out[name].nbytes for name in OUT_NAMES)
    assert outputs == 8 * len(OUT_NAMES) * n
    assert (peak - outputs) / n <= 200
