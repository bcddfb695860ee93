"""Tests that guard goals which, on their own, no other test would notice breaking (issue 9, "Tests
that guard the goals"). Each was checked against a deliberate breakage of the code it guards:

(a) constraint projection switched off in `Simulator.run` (the recorded states then drift to 2.3e-8 in
    5 s, 3.8e-7 in 20 s);
(b) the finite-value check of `output.write_csv` removed (NaN would be written);
(c) the steady residual tolerance `steady_state.RESIDUAL_TOL` set to 1e10 (a point with no steady state
    would come back as a result).
"""
import math

import numpy as np
import pytest

from castor_casadi.steady import thesis as steady_state
from castor_casadi.output import NonFiniteResultError, write_csv
from castor_casadi.parameters import Parameters
from castor_casadi.simulation import Simulator
from castor_casadi.steady.thesis import SteadyStateError, solve_steady, sweep


# --- (a) constraint projection --------------------------------------------------------------------------
def test_simulation_projects_drift_back_onto_the_constraints():
    """A 5 s run in a turn drifts past drift_tol = 1e-9 twice: both times the state is projected, so no
    recorded state violates the constraints by more than drift_tol (recomputed here state by state).
    Without the projection the recorded violation grows to 2.3e-8."""
    sim = Simulator()
    P = Parameters.table_ii(phi_x=0.1, r_turn=-1.5)
    p = P.to_vector()
    res = sim.run(P, t_end=5.0, stop_at_steady=False)                # default drift_tol = 1e-9
    assert res.t[-1] == pytest.approx(5.0) and res.projections >= 1
    violation = np.array([sim.violation(q, qd, p) for q, qd in zip(res.q, res.qd)])
    assert violation.max() <= 1e-9
    assert violation.min() <= 1e-12                       # the projected states are back on the manifold


def test_projection_is_the_least_correction_onto_the_manifold():
    """project() lands on the constraints (violation <= 1e-12) and moves a slightly perturbed state only
    by about the perturbation (A.157 is a least-squares step along the constraint gradient)."""
    sim = Simulator()
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.05, r_turn=2.0)
    p = P.to_vector()
    q0, qd0 = sim.initial_state(P)
    assert sim.violation(q0, qd0, p) <= 1e-12
    q1, qd1 = q0.copy(), qd0.copy()
    q1[5] += 1e-4                                         # lift D off the floor
    qd1[4] += 1e-3                                        # and swivel
    assert sim.violation(q1, qd1, p) > 1e-5
    q2, qd2 = sim.project(q1, qd1, p)
    assert sim.violation(q2, qd2, p) <= 1e-12
    assert np.max(np.abs(q2 - q0)) <= 2e-4 and np.max(np.abs(qd2 - qd0)) <= 2e-3


# --- (b) nothing writes NaN -------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_write_csv_refuses_non_finite_values_and_writes_nothing(tmp_path, bad):
    path = tmp_path / "out.csv"
    data = np.array([[0.0, 1.0], [2.0, bad]])
    with pytest.raises(NonFiniteResultError, match=r"out\.csv: refusing to write a non-finite value "
                                                   r"\(row 1, column 'F_t \[N\]'\)"):
        write_csv(path, ["delta [rad]", "F_t [N]"], data, ["a comment"])
    assert list(tmp_path.iterdir()) == []                 # no file, no temporary file
    path.write_text("earlier result\n")
    with pytest.raises(NonFiniteResultError):
        write_csv(path, ["delta [rad]", "F_t [N]"], data)
    assert path.read_text() == "earlier result\n"          # an existing file is not replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_write_csv_writes_finite_values_whole(tmp_path):
    path = write_csv(tmp_path / "ok.csv", ["a [m]", "b [N]"], [[1.5, -2.0], [3.0, 1e-12]], ["c"])
    provenance, text = path.read_text().split("\n", 2)[:2], path.read_text().split("\n", 2)[2]
    assert provenance[0].startswith("# written by castor_casadi") and provenance[1].startswith("# command: ")
    assert text == "# c\na [m],b [N]\n1.5,-2\n3,1e-12\n"


# --- (c) the steady residual tolerance ------------------------------------------------------------------
NO_STEADY_STATE = dict(L_ex=0.6)       # trail longer than the castor's distance a_f1 = 0.44 m from B
KAPPA = 5.0


def test_no_steady_state_exists_at_the_guard_point():
    """The wheel's rolling direction must be perpendicular to the line from the turn centre to its
    contact point: kappa a_F cos(delta) + (kappa b_F - 1) sin(delta) = kappa L_ex (the planar geometry of
    `steady_state.initial_guess`, upright axis). With b_F = 0 it has a solution only if
    kappa^2 (L_ex^2 - a_F^2) <= 1; at L_ex = 0.6 m, kappa = 5 1/m the left side is 4.16."""
    P = Parameters.table_ii(**NO_STEADY_STATE)
    assert KAPPA ** 2 * (P.L_ex ** 2 - P.a_f1 ** 2) > 4
    # what Newton stops at: a finite residual far above any tolerance
    r = solve_steady(P, KAPPA, branch="trailing", tol=math.inf)
    assert math.isfinite(r.residual) and r.residual > 0.1


def test_default_tolerance_rejects_a_point_that_did_not_converge():
    """The default tolerance itself must reject that point: solve_steady and sweep raise and name the
    residual. (With RESIDUAL_TOL = 1e10 both returned a 'steady state' with residual 0.87.)"""
    P = Parameters.table_ii(**NO_STEADY_STATE)
    with pytest.raises(SteadyStateError, match=r"residual \d\.\d+e-01 > 1\.0e-10"):
        solve_steady(P, KAPPA, branch="trailing")
    with pytest.raises(SteadyStateError, match=r"residual"):
        sweep(P, kappa=np.array([0.0, KAPPA]), branch="trailing")
    assert solve_steady(P, 0.0, branch="trailing").residual <= 1e-12      # the same design in a straight line


def test_residual_tolerance_is_tight():
    """Every converged point of the suite reaches about 1e-14; 1e-10 leaves room for round-off only."""
    assert 0 < steady_state.RESIDUAL_TOL <= 1e-9
    r = solve_steady(Parameters.table_ii(phi_x=0.1), 0.5)
    assert r.residual <= 1e-3 * steady_state.RESIDUAL_TOL
