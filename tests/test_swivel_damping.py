"""The castor's viscous swivel damping c_delta (not in the thesis): a moment -c_delta delta_dot about d3 on
the fork and the opposite on the chair. Its power is -c_delta delta_dot^2 and the energy balance holds with
it; Lagrange = TMT; steady states (delta_dot = 0) do not depend on it; chair files carry it; a negative
value is refused; the thesis model (c_delta bound to 0) is unchanged (test_thesis_regression, codegen)."""
import casadi as ca
import numpy as np
import pytest

from castor_casadi.chair import Chair, ChairError, builtin
from castor_casadi.steady import solve
from castor_casadi.mechanics import system as mechanics
from castor_casadi.model import chair_model
from test_chair_invariants import _power_functions, consistent_state, random_state, random_values
from test_chair_model import relative_error

C_DELTA = {"f1": 0.3, "f2": 0.7}


@pytest.fixture(scope="module")
def four_wheel():
    chair = builtin("four_wheel")
    return chair, chair_model(chair.structure, "free")


def test_damping_power_and_energy_balance(rng, four_wheel):
    """Each castor's damping moments together do the power -c_delta delta_dot^2 (to 1e-12), and dE/dt equals
    the power of every non-conservative force and moment plus the constraints' (to 1e-12 of the largest)."""
    chair, m = four_wheel
    grad_E, power, names = _power_functions(m)
    for _ in range(3):
        v = random_values(rng, chair) | {f"{c}.c_delta": x for c, x in C_DELTA.items()}
        p = m.layouts["p"].pack(v)
        q, qd = consistent_state(rng, m, p, v)
        qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
        E_q, E_qd = (x.full().ravel() for x in grad_E(q, qd, p))
        P = power(q, qd, p, lam).full().ravel()
        dE = E_q @ np.asarray(qd).ravel() + E_qd @ qdd
        assert abs(dE - P.sum()) <= 1e-12 * max(1.0, np.abs(P).max(), abs(dE))
        damping = [i for i, n in enumerate(names) if n.startswith("swivel_damping")]
        assert len(damping) == 4                                      # a pair per castor
        qd_named = dict(zip(m.layouts["q_dot"].names, np.asarray(qd).ravel()))
        expected = -sum(x * qd_named[m.name("delta", c) + "_dot"] ** 2 for c, x in C_DELTA.items())
        assert abs(P[damping].sum() - expected) <= 1e-12 * max(1.0, abs(expected))
        assert abs(expected) > 1e-3                                   # the damper does work here


def test_lagrange_equals_tmt_with_damping(rng, four_wheel):
    """M_bar and f by Lagrange from the assembled system (the moments through d omega / d q_dot) equal
    the model's TMT to 1e-9 with damping, and the damping changes f."""
    chair, m = four_wheel
    M_l, f_l = mechanics.lagrange(m.system)
    lagrange = ca.Function("lagrange", [m.q, m.qd, m.p], [M_l, f_l])
    for _ in range(3):
        v = random_values(rng, chair) | {f"{c}.c_delta": x for c, x in C_DELTA.items()}
        p = m.layouts["p"].pack(v)
        q, qd = random_state(rng, m, v)
        M, f = lagrange(q, qd, p)
        assert relative_error(M, m["M_bar"](q, p)) <= 1e-9
        assert relative_error(f, m["f"](q, qd, p)) <= 1e-9
        f0 = m["f"](q, qd, m.layouts["p"].pack(v | {"f1.c_delta": 0.0, "f2.c_delta": 0.0}))
        assert np.abs((f - f0).full()).max() > 1e-6                   # the damping enters f


def test_steady_state_independent_of_damping():
    """delta_dot = 0 in a steady state: every output of steady.solve is the same to 1e-15."""
    chair = builtin("four_wheel")
    damped = chair.with_(**{f"{c}.c_delta": x for c, x in C_DELTA.items()})
    for kappa in (0.0, 0.8, -1.5):
        a, b = _flat(solve(chair, kappa).as_json()), _flat(solve(damped, kappa).as_json())
        assert a.keys() == b.keys() and len(a) > 20
        for k in a:
            if isinstance(a[k], float):
                assert abs(a[k] - b[k]) <= 1e-15 * max(1.0, abs(a[k])), (k, a[k], b[k])
            else:
                assert a[k] == b[k], k


def _flat(d, prefix="") -> dict:
    """A JSON tree as {path: leaf}."""
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else None
    if items is None:
        return {prefix: d}
    return {k: x for key, val in items for k, x in _flat(val, f"{prefix}/{key}").items()}


def test_negative_damping_refused():
    """The key, the value and the range."""
    with pytest.raises(ChairError, match=r"f2\.c_delta = -0\.1 .*range \[0, inf\)"):
        builtin("four_wheel").with_(**{"f2.c_delta": -0.1})


def test_chair_file_round_trip(tmp_path):
    """TOML key c_delta is saved and loads back identically."""
    damped = builtin("four_wheel").with_(**{f"{c}.c_delta": x for c, x in C_DELTA.items()})
    assert "c_delta = 0.7" in damped.to_toml()
    path = tmp_path / "damped.toml"
    damped.save_toml(path)
    back = Chair.from_toml(path)
    assert back == damped and back.component("f2").c_delta == 0.7
    # a thesis-shaped chair with damping has no thesis Parameters (the thesis has no swivel damping)
    with pytest.raises(ChairError, match="c_delta = 0.3"):
        builtin("thesis").with_(**{"f1.c_delta": 0.3}).to_parameters()
