"""The chair's rest loads (castor_casadi.chair.statics, pure numpy) against the springs-mode model: the
castors' contact points at delta = 0 equal the model's; the linearised plate's loads equal the model's rest
state (castors held at delta = 0) up to the small-deflection error, which falls like 1/k; on equal springs
with the castors on one line they are the closed-form plate loads."""
import dataclasses

import casadi as ca
import numpy as np
import pytest

from castor_casadi.chair import Spring, builtin
from castor_casadi.chair.statics import castor_points, contact_position
from castor_casadi.model import chair_model
from test_chair_model import FOUR_WHEEL, two_castor_p
from test_chair_springs import four_wheeled_on_springs, plate_loads, rest_state

SPRING_CASTOR = builtin("spring_castor")


def test_castor_points_at_delta_zero_equal_the_model(rng):
    """F, A and C of random castors (cant, rake, bank, lateral trail, torus tyres) at the reference pose,
    delta = 0, from the chair's closed form and from the model's components, to 1e-12 m."""
    m = chair_model(FOUR_WHEEL.structure, "free")
    parts = [m.system[c] for c in m.castors]
    points = ca.Function("points", [m.q, m.p], [ca.horzcat(*(p["r_" + k] - p["r_D"] for p in parts)) for k in "FAC"])
    for _ in range(6):
        values = two_castor_p(rng)
        chair = FOUR_WHEEL.with_(**{k: v for k, v in values.items() if k.startswith("f")})
        q = m.layouts["q"].pack({n: 0.0 for n in m.layouts["q"].names})
        model = [x.full() for x in points(q, m.layouts["p"].pack(values))]
        for i, c in enumerate(chair.castors):
            closed = castor_points(c)
            for j, key in enumerate("FAC"):
                assert np.abs(model[j][:, i] - closed[key]).max() <= 1e-12, (c.name, key)
            assert contact_position(c) == pytest.approx((c.a_f + model[2][0, i], c.b_f + model[2][1, i]),
                                                        abs=1e-12)


def _stiffer(chair, factor):
    """Every spring ``factor`` times stiffer with the same preload force k dz."""
    def stiffen(c):
        s = c.support
        return dataclasses.replace(c, support=Spring(s.k * factor, s.c, s.dz / factor))
    return dataclasses.replace(chair, castors=tuple(map(stiffen, chair.castors)),
                               wheels=tuple(map(stiffen, chair.wheels)))


def _model_rest(chair):
    """(loads by wheel name, the chair's pitch and roll) of the model's rest state, castors at delta = 0."""
    m = chair_model(chair.structure, "free")
    state, F_n, _ = rest_state(m, dict(zip(m.layouts["p"].names, chair.to_vector())), locked=True)
    names = [n.removeprefix("normal_") for n in m.constraint_names[:m.system.n_h]]
    q = dict(zip(m.layouts["q"].names, np.asarray(state).ravel()))
    return dict(zip(names, F_n)), abs(q["zeta_y"]) + abs(q["zeta_x"])


@pytest.mark.parametrize("masses", [False, True])
def test_rest_loads_equal_the_springs_model_at_rest(masses):
    """spring_castor (canted castor on a soft preloaded spring, stiff tyres; with fork and wheel masses
    too): the chair's rest loads equal the model's rest state to within W * tilt, the geometric
    small-deflection error. Why that bound: the statics takes the reference geometry; the model's chair
    pitches and rolls by tilt = |zeta_y| + |zeta_x| (rad) on its springs, which moves each contact sideways
    by its depth below the chair (the stem and wheel, <= 0.3 m) times tilt, and a load changes by W times
    that shift over the footprint (>= 0.28 m). Measured: 1.5e-4 W at tilt 6.8e-4 rad. The error is the
    deflection's: ten times stiffer springs (same preload forces) divide it by 5 to 20 (like 1/k)."""
    chair = SPRING_CASTOR
    if masses:
        chair = chair.with_(**{f"{c.name}.{k}": x for c in chair.castors for k, x in (("m_f", 0.8), ("m_w", 0.5))})
    W = chair.body.m_wc * chair.environment.g
    weight = W + sum((c.m_f + c.m_w) * chair.environment.g for c in chair.castors)
    errors = []
    for factor in (1.0, 10.0):
        stiff = _stiffer(chair, factor)
        statics = stiff.rest_loads()
        model, tilt = _model_rest(stiff)
        assert sum(statics.values()) == pytest.approx(weight, rel=1e-12)
        assert sum(model.values()) == pytest.approx(weight, rel=1e-12)
        errors.append(max(abs(model[n] - statics[n]) for n in statics) / W)
        assert errors[-1] <= tilt
    assert errors[0] > 1e-5                                        # the geometric effect is there
    assert 5 < errors[0] / errors[1] < 20


def test_equal_springs_four_wheeler_gives_the_closed_form_plate_loads():
    """Two upright castors on one line and the rear wheels on equal springs (test_chair_springs's chair,
    b_G = 0.03 m): the rest loads are the closed-form plate loads to 1e-12, at the contacts (213, 163, 347,
    276 N; loaded at the mounts they would be 192, 141, 369, 298 N) whatever k."""
    for k in (1e5, 1e9):
        chair = four_wheeled_on_springs(k)
        loads = chair.rest_loads()
        plate = plate_loads(chair)
        assert np.abs(np.array([loads[c.name] for c in chair.components]) - plate).max() <= 1e-12 * plate.max()
        assert [round(loads[n]) for n in ("f1", "f2", "r1", "r2")] == [213, 163, 347, 276]


@pytest.mark.heavy
def test_rest_loads_equal_the_slow_steady_state_without_rolling_resistance(monkeypatch):
    """the steady solver's springs-mode steady state of spring_castor rolling straight at 1 cm/s without
    rolling resistance (nothing then loads the chair but its weight) has the rest loads to within W * tilt,
    as the model's rest state (its castor f1 trails at its own small steady swivel, 5 mrad, instead of
    delta = 0). With rolling resistance the loads shift by its moment about the ground, sum f_r N r over the
    wheelbase (a free wheel passes its contact's horizontal force to its hub): 2e-3 W here."""
    from castor_casadi.steady import solve
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")             # a point, not the seconds of compiling C
    W = SPRING_CASTOR.body.m_wc * SPRING_CASTOR.environment.g
    errors, tilt = {}, {}
    for name, chair in (("no rolling resistance", SPRING_CASTOR.with_(f_rf=0.0, f_rr=0.0)),
                        ("rolling resistance", SPRING_CASTOR)):
        s = solve(chair, 0.0, v_wc=0.01)
        loads, statics = {w["name"]: w["F_n"] for w in s.wheels}, chair.rest_loads()
        errors[name] = max(abs(loads[n] - statics[n]) for n in statics) / W
        tilt[name] = abs(s.pose["zeta_y"]) + abs(s.pose["zeta_x"])
    assert errors["no rolling resistance"] <= tilt["no rolling resistance"]
    assert errors["rolling resistance"] > 5 * errors["no rolling resistance"]
    # the loads' pitch moment about G is the rolling resistance's, f N r at every wheel's hub height (to the
    # geometric 0.09 N m of the pitched chair)
    x = {c.name: c.x_C for c in s.castors} | {w.name: w.a for w in SPRING_CASTOR.wheels}
    radius = {c.name: c.r_w for c in SPRING_CASTOR.castors} | {w.name: w.r for w in SPRING_CASTOR.wheels}
    f_r = {c.name: SPRING_CASTOR.environment.f_rf for c in SPRING_CASTOR.castors} | {
        w.name: SPRING_CASTOR.environment.f_rr for w in SPRING_CASTOR.wheels}
    moment = sum(loads[n] * x[n] for n in loads) - W * SPRING_CASTOR.a_G
    rolling = sum(f_r[n] * loads[n] * radius[n] for n in loads)
    assert abs(moment + rolling) <= 0.1 * rolling
