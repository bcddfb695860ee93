"""The thesis model against its stored values (tests/data/thesis_regression.json, written by
tests/data/make_thesis_regression.py before the model was assembled from components): the full EoM set
of four model variants on random designs and states, and steady states at three curvatures, to 1e-12.

The values were stored when a castor's rolling resistance was f_rf times its slider's load; it is now
f_rf times the contact's normal load, the slider's load plus the castor's weight (docs/physics.md, section 4).
A design is therefore evaluated with the rolling resistance coefficient that gives the stored law exactly,
f_rf' = f_rf F_slider / (F_slider + (m_f + m_w) g), which leaves every other number as stored: the stored
values check everything but the normal load, and test_rolling_resistance_uses_the_contact_normal_load
checks that."""
import json
from pathlib import Path

import numpy as np
import pytest

from castor_casadi.steady import thesis as steady_state
from castor_casadi.model import model
from castor_casadi.parameters import Parameters

DATA = json.loads((Path(__file__).parent / "data" / "thesis_regression.json").read_text())
TOL = 1e-12
INPUTS = {"M_bar": ("q", "p"), "f": ("q", "qd", "p"), "C": ("q", "qd", "p"), "C_q": ("q", "p"),
          "Cqq_qd": ("q", "qd", "p")}


def stored_design(params: dict) -> Parameters:
    """The stored design, its f_rf scaled so that f_rf' x the normal load = f_rf x the slider's load."""
    p = Parameters(**params)
    slider = p.P_f * p.m_wc * p.g
    return p.with_(f_rf=p.f_rf * slider / (slider + (p.m_f + p.m_w) * p.g))


def close(actual, stored, tol=TOL):
    actual = np.asarray(actual.full() if hasattr(actual, "full") else actual, float)
    stored = np.asarray(stored, float).reshape(actual.shape)
    return np.max(np.abs(actual - stored)) <= tol * max(1.0, np.max(np.abs(stored)))


@pytest.mark.parametrize("variant", sorted(DATA["eom"][0]["values"]))
def test_eom_set_matches_stored_values(variant):
    caregiver, rolling, method = variant.split("/")
    m = model(caregiver, rolling, method)
    for case in DATA["eom"]:
        args = {"q": np.array(case["q"]), "qd": np.array(case["qd"]), "p": stored_design(case["params"]).to_vector()}
        stored = case["values"][variant]
        for name, ins in INPUTS.items():
            assert close(m[name](*(args[i] for i in ins)), stored[name]), (variant, name)
        qdd, lam = m["rhs"](args["q"], args["qd"], args["p"])
        assert close(qdd, stored["qdd"]) and close(lam, stored["lam"]), variant


def test_steady_states_match_stored_values():
    for point in DATA["steady"]:
        s = steady_state.solve_steady(stored_design(point["params"]), kappa=point["kappa"])
        assert (s.branch, s.stable) == (point["branch"], point["stable"])
        got = s.as_json()
        for key, value in point["outputs"].items():
            if key == "residual":
                assert got[key] <= 1e-13
            else:
                assert abs(got[key] - value) <= TOL * max(1.0, abs(value)), (point["design"], point["kappa"], key)


def test_rolling_resistance_uses_the_contact_normal_load():
    """Eq. 10 on the contact's normal force F_n (the slider's load and the castor's weight), not on the
    slider's load alone: with a 0.8 kg castor on Table II's chair, F_n = 333.33 + 0.8 g = 341.18 N and
    F_l = -f_rf F_n = -6.824 N on a hard floor (it was -6.667 N); massless (Table II), F_n is the slider's
    load, as before."""
    for m_f, m_w in ((0.5, 0.3), (0.0, 0.0), (1.2, 0.4)):
        for kappa in (0.0, 0.7):
            p = Parameters.table_ii("hard", m_f=m_f, m_w=m_w, I_w_s=1e-3 * (m_w > 0), I_w_d=5e-4 * (m_w > 0))
            s = steady_state.solve_steady(p, kappa=kappa)
            assert s.F_n == pytest.approx(p.P_f * p.m_wc * p.g + (m_f + m_w) * p.g, rel=1e-12)
            assert s.F_l == pytest.approx(-p.f_rf * s.F_n, rel=1e-12)
    p = Parameters.table_ii("hard", m_f=0.5, m_w=0.3)
    s = steady_state.solve_steady(p, kappa=0.0)
    assert round(s.F_n, 2) == 341.18 and round(s.F_l, 3) == -6.824
