"""castor_casadi.stability.linearise on the thesis chair (a system other than the bicycle, tests/test_bicycle.py): the
constrained castor's linearisation reproduces the steady-state module's swivel eigenvalue; operating
points off the constraints or not steady and bad state choices are refused; the crossing root solve."""
import numpy as np
import pytest

from castor_casadi.layout import Q, QD
from castor_casadi.stability.linearise import ConstrainedEquations, Linearisation, LinearisationError, crossings
from castor_casadi.model import model
from castor_casadi.parameters import P_LAYOUT, Parameters
from castor_casadi.steady.thesis import solve_steady

DESIGNS = [{}, dict(phi_x=0.1, phi_y=0.05), dict(phi_x=-0.12, sigma=0.08, L_ey=0.01, m_f=0.4, m_w=0.6,
                                                 I_w_s=0.003, I_w_d=0.0015, I_f1=1e-3, I_f2=2e-3, I_f3=1e-3)]


def _straight(P):
    """(q0, qd0, p) of the thesis chair's exact steady straight-line state (kappa = 0)."""
    s = solve_steady(P, 0.0)
    p = P.to_vector()
    p[P_LAYOUT.index("kappa")] = 0.0
    q0 = Q.pack({n: 0.0 for n in Q.names} | dict(delta=s.delta, z_D=s.z_D))
    qd0 = QD.pack({n: 0.0 for n in QD.names} | dict(x_B_dot=P.v_wc, theta_dot=s.theta_dot))
    return s, q0, qd0, p


@pytest.fixture(scope="module")
def chair():
    return Linearisation(ConstrainedEquations.from_model(model("constraint", "exact", "tmt")),
                         coordinates=("zeta_z", "delta"), speeds=())


@pytest.mark.parametrize("design", DESIGNS)
def test_swivel_eigenvalue_equals_steady_state(chair, design):
    """With the caregiver's motion prescribed the castor has no velocity freedom: the minimal state is
    (zeta_z, delta), the eigenvalues 0 (heading) and d delta_dot / d delta of the steady-state module."""
    s, q0, qd0, p = _straight(Parameters.table_ii("hard", **design))
    lm = chair.at(q0, qd0, p)
    assert lm.states == ("zeta_z", "delta")
    assert set(lm.ignorable) == {"x_B", "y_B", "theta"}           # detected: position and wheel angle
    lam = np.sort(lm.eigenvalues.real)
    assert abs(lam[0] - s.eigenvalue) <= 1e-9 * max(1.0, abs(s.eigenvalue))
    assert abs(lam[1]) <= 1e-12
    assert lm.invariance <= 1e-12
    if not design:
        assert lam[0] == pytest.approx(-16.0, abs=1e-9)           # the default conditions


def test_bad_operating_points_are_refused(chair):
    s, q0, qd0, p = _straight(Parameters())
    off = q0.copy()
    off[Q.index("z_D")] += 1e-3                                   # contact point 1 mm off the ground
    with pytest.raises(LinearisationError, match="violates the constraints"):
        chair.at(off, qd0, p)
    fast = qd0.copy()
    fast[QD.index("theta_dot")] *= 1.01                           # the wheel slips
    with pytest.raises(LinearisationError, match="violates the constraints"):
        chair.at(q0, fast, p)
    lin = Linearisation(ConstrainedEquations.from_model(model("constraint", "exact", "tmt")),
                        coordinates=("zeta_z", "delta", "z_D"), speeds=())
    with pytest.raises(LinearisationError, match="3 independent states given .* has 2 here"):
        lin.at(q0, qd0, p)
    with pytest.raises(LinearisationError, match="unknown state 'lean'"):
        Linearisation(ConstrainedEquations.from_model(model()), coordinates=("lean",), speeds=())
    with pytest.raises(LinearisationError, match="not ignorable"):
        Linearisation(ConstrainedEquations.from_model(model()), coordinates=("delta",), speeds=(),
                      ignorable=("zeta_z", "x_B", "y_B", "theta")).at(q0, qd0, p)


def test_not_steady_is_refused():
    """The free-input chair pushed by F_P from rest accelerates: not a steady motion."""
    P = Parameters().with_(F_P=20.0)
    s, q0, qd0, p = _straight(P)
    p[P_LAYOUT.index("F_P")] = 20.0
    lin = Linearisation(ConstrainedEquations.from_model(model("free", "exact", "tmt")),
                        coordinates=("zeta_z", "delta"), speeds=("x_B_dot", "zeta_z_dot"))
    with pytest.raises(LinearisationError, match=r"not a steady motion: max \|q_dd\| = "):
        lin.at(q0, qd0, p)


def test_crossings_root_solve():
    """Bracketed on the grid, refined to the float resolution; direction and kind of the crossing."""
    eig = lambda v: np.array([v - np.pi, -1.0 + 1j * v, -1.0 - 1j * v])     # noqa: E731
    found = crossings(eig, np.linspace(0.0, 10.0, 4))
    assert len(found) == 1
    assert abs(found[0].speed - np.pi) <= 2 * np.spacing(np.pi)
    assert not found[0].stabilising and not found[0].oscillatory
    weave = lambda v: np.array([(2.0 - v) + 3j, (2.0 - v) - 3j, -5.0])      # noqa: E731
    (c,) = crossings(weave, [0.0, 0.5, 7.0])
    assert c.stabilising and c.oscillatory and abs(c.speed - 2.0) <= 1e-15
    assert crossings(weave, [3.0, 4.0]) == []
