"""Invariants of the chair models on every built-in chair (chair.BUILTINS), in both caregiver modes:
Lagrange = TMT, power balance (dE/dt = the power of the non-conservative forces, dampers and the
caregiver's constraints; energy conservation in free rolling), mirror symmetry, and the consistency of
the constraint Jacobians with the constraints. Each model is built once (chair_model's cache); designs and
states are random around each chair's own design (every castor's geometry, torus tyre, masses and
inertias; springs mode: G's height and lateral position, inertias, dampers)."""
import casadi as ca
import numpy as np
import pytest

from castor_casadi.chair import BUILTINS, builtin
from castor_casadi.mechanics import system as mechanics
from castor_casadi.model import chair_model
from test_chair_model import relative_error
from test_chair_springs import springs_chair

#: every built-in in both caregiver modes, and a one-castor chair in springs mode (test_chair_springs's
#: three-wheeler: canted castor on a preloaded spring, G 0.3 m high), whose castor keeps the thesis's names
CASES = [(name, caregiver) for name in BUILTINS for caregiver in ("constraint", "free")] + [
    ("three_springs", "free")]
N_DRAWS = 3
#: components that the mirror maps onto each other (by mirrored mount position at the built-in design)
MIRRORED = ("b_f", "phi_x", "sigma", "L_ey", "b")


def random_values(rng, chair) -> dict:
    """p values (by name) of a random design around ``chair``'s: every castor's cant, rake, bank, trails,
    stem, wheel, torus tyre, masses, inertias and swivel damping; speed, curvature, push and free moment; springs mode:
    G's lateral position and height, roll and pitch inertias, dampers (mounts, shares, stiffnesses and
    preloads kept, so the chair still stands on its wheels)."""
    v = dict(zip(chair.p_layout().names, chair.to_vector()))
    for c in chair.castors:
        r_w = rng.uniform(0.05, 0.12)
        v |= {f"{c.name}.phi_x": rng.uniform(-0.2, 0.2), f"{c.name}.phi_y": rng.uniform(-0.2, 0.2),
              f"{c.name}.sigma": rng.uniform(-0.2, 0.2), f"{c.name}.L_ex": rng.uniform(0.03, 0.08),
              f"{c.name}.L_ey": rng.uniform(-0.02, 0.02), f"{c.name}.L_df": rng.uniform(0.1, 0.25),
              f"{c.name}.r_w": r_w, f"{c.name}.r_c": rng.uniform(0, 0.5) * r_w,
              f"{c.name}.m_w": rng.uniform(0.2, 2), f"{c.name}.m_f": rng.uniform(0.2, 2),
              f"{c.name}.I_w_s": rng.uniform(1e-3, 1e-2), f"{c.name}.I_w_d": rng.uniform(5e-4, 5e-3),
              **{f"{c.name}.I_f{i}": rng.uniform(1e-4, 5e-3) for i in (1, 2, 3)},
              f"{c.name}.c_delta": rng.uniform(0, 0.5)}
    v |= {"v_wc": rng.choice([-1, 1]) * rng.uniform(0.3, 1.2), "kappa": rng.uniform(-1, 1),
          "F_P": rng.uniform(-20, 20), "M_P": rng.uniform(-5, 5), "I_B3_G": rng.uniform(2, 10),
          "b_P": rng.uniform(-0.3, 0.3)}
    if chair.load_mode == "springs":
        v |= {"b_G": rng.uniform(-0.05, 0.05), "h_G": rng.uniform(0, 0.5), "I_B1_G": rng.uniform(5, 15),
              "I_B2_G": rng.uniform(5, 15)}
        v |= {f"{c.name}.c": rng.uniform(50, 500) for c in chair.components}
    return v


def random_state(rng, m, v):
    """A random (q, qd) near the chair's pose: any planar position, heading, wheel angles and swivels; the
    sliders near their wheels' radii, heave, pitch and roll of a few centimetres and hundredths."""
    names = m.layouts["q"].names
    q = {n: rng.normal() for n in names}
    q |= {n: rng.uniform(-0.05, 0.05) for n in ("z_B", "zeta_y", "zeta_x") if n in q}
    for c in m.castors:
        q[m.name("z_D", c)] = -v[f"{c}.L_df"] - v[f"{c}.r_w"] + rng.uniform(-0.02, 0.02)
    q |= {n: -v[n.removeprefix("z_H_") + ".r"] for n in names if n.startswith("z_H_")}
    return m.layouts["q"].pack(q), rng.normal(size=len(names))


def consistent_state(rng, m, p, v):
    """A random state projected onto the constraints (every contact, every no-slip row, the caregiver's)."""
    q, qd = random_state(rng, m, v)
    for _ in range(8):
        q = m["project_q_step"](q, p)[0]
    qd = m["project_qd"](q, qd, p)
    assert float(m["violation"](q, qd, p)) <= 1e-12
    return q, qd


@pytest.fixture(params=CASES, ids=[f"{n}-{c}" for n, c in CASES])
def case(request):
    name, caregiver = request.param
    chair = springs_chair() if name == "three_springs" else builtin(name)
    return chair, chair_model(chair.structure, caregiver)


@pytest.fixture
def draws(rng, case):
    chair, m = case
    out = []
    for _ in range(N_DRAWS):
        v = random_values(rng, chair)
        out.append((v, m.layouts["p"].pack(v)))
    return out


# --- Lagrange = TMT -----------------------------------------------------------------------------------------
@pytest.mark.heavy
def test_lagrange_equals_tmt(rng, case, draws):
    """M_bar and f by Lagrange (F.C) from the assembled system equal the model's TMT (F.D) to 1e-9."""
    chair, m = case
    M_l, f_l = mechanics.lagrange(m.system)
    lagrange = ca.Function("lagrange", [m.q, m.qd, m.p], [M_l, f_l])
    for v, p in draws:
        q, qd = random_state(rng, m, v)
        M, f = lagrange(q, qd, p)
        assert relative_error(M, m["M_bar"](q, p)) <= 1e-9
        assert relative_error(f, m["f"](q, qd, p)) <= 1e-9


# --- power balance ------------------------------------------------------------------------------------------
def _power_functions(m):
    """(grad_E: (q, qd, p) -> (dE/dq, dE/dqd), power: (q, qd, p, lambda) -> the powers of every
    non-conservative force (F . v of its point; rolling resistance, push, dampers), moment (M . omega) and
    of the constraint forces (-lambda . C_q qd: the caregiver's rows; zero for the rolling rows))."""
    s = m.system
    T, V = m["energy"](m.q, m.qd, m.p)
    E = T + V
    lam = ca.SX.sym("lam", m.n_c)
    terms = [ca.dot(F.vector_N, s.velocity(F.point_N)) for F in s.forces if F.potential is None]
    terms += [ca.dot(M.vector_N, M.omega_N) for M in s.moments]
    terms.append(-ca.dot(lam, m.C_q @ m.qd))
    names = [F.name for F in s.forces if F.potential is None] + [M.name for M in s.moments] + ["constraints"]
    return (ca.Function("grad_E", [m.q, m.qd, m.p], [ca.gradient(E, m.q), ca.gradient(E, m.qd)]),
            ca.Function("power", [m.q, m.qd, m.p, lam], [ca.vertcat(*terms)]), names)


@pytest.mark.heavy
def test_power_balance(rng, case, draws):
    """dE/dt along the motion (q_dd of rhs) equals the power of the non-conservative forces and moments
    plus the constraints' power to 1e-12 (relative to the largest term), at states on the constraints;
    in free rolling (no rolling resistance, push, free moment, dampers or swivel damping, free caregiver) dE/dt = 0."""
    chair, m = case
    grad_E, power, names = _power_functions(m)
    dampers = [i for i, n in enumerate(names) if n.startswith("damper")]
    free_rolling = {"f_rf": 0.0, "f_rr": 0.0, "F_P": 0.0, "M_P": 0.0} | {
        f"{c.name}.c": 0.0 for c in chair.components if chair.load_mode == "springs"} | {
        f"{c.name}.c_delta": 0.0 for c in chair.castors}
    for i, (v, p) in enumerate(draws):
        if i == 0 and m.options.caregiver == "free":
            v = v | free_rolling
            p = m.layouts["p"].pack(v)
        q, qd = consistent_state(rng, m, p, v)
        qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
        E_q, E_qd = (x.full().ravel() for x in grad_E(q, qd, p))
        dE = [E_q @ np.asarray(qd).ravel(), E_qd @ qdd]
        P = power(q, qd, p, lam).full().ravel()
        scale = max(1.0, np.abs(P).max(), *np.abs(dE))
        assert abs(sum(dE) - P.sum()) <= 1e-12 * scale
        if v.get("f_rf") == 0.0 and m.options.caregiver == "free":
            assert np.abs(P).max() <= 1e-12 * scale and abs(sum(dE)) <= 1e-12 * scale     # E conserved
            assert max(np.abs(dE)) > 1e-3                        # while energy moves between T and V
        elif dampers:
            assert np.abs(P[dampers]).max() > 1e-3              # the dampers do work


# --- mirror symmetry ----------------------------------------------------------------------------------------
def _partners(chair) -> dict:
    """Component name -> the component at its mirrored mount position (itself on the centre line)."""
    pos = {c.name: (c.a_f, c.b_f) if hasattr(c, "a_f") else (c.a, c.b) for c in chair.components}
    out = {}
    for n, (a, b) in pos.items():
        match = [k for k, (a2, b2) in pos.items() if abs(a2 - a) < 1e-12 and abs(b2 + b) < 1e-12]
        assert len(match) == 1, (n, match)
        out[n] = match[0]
    return out


def mirror_values(v: dict, partners: dict) -> dict:
    """The chair mirrored in its plane b2 -> -b2: component X's parameters, mirrored, go to its partner;
    lateral positions, cant, bank, lateral trail, push point, G's b_G, curvature and free moment flip."""
    out = {}
    for name, x in v.items():
        comp, _, key = name.rpartition(".")
        flip = key in MIRRORED if comp else name in ("b_P", "b_G", "kappa", "M_P")
        out[f"{partners[comp]}.{key}" if comp else name] = -x if flip else x
    return out


def _mirror_maps(m, partners):
    """Index permutations and signs of q, lambda and reactions under the mirror."""
    q_names, lam_names, r_names = (m.layouts[k].names for k in ("q", "lambda", "reactions"))
    rename = {}
    for c in m.castors:
        for kind in ("theta", "delta", "z_D", "normal", "longitudinal", "tangent", "F_t"):
            rename[m.name(kind, c)] = m.name(kind, partners[c])
    wheels = [n for n in partners if n not in m.castors]
    rename |= {f"{k}_{w}": f"{k}_{partners[w]}" for w in wheels for k in ("z_H", "normal")}
    flipped = {"y_B", "zeta_z", "zeta_x", "B_tangent", "fixed_rotation", "M_prime_P"} | {
        m.name(k, c) for c in m.castors for k in ("delta", "tangent", "F_t")}

    def maps(names):
        index = [names.index(rename.get(n, n)) for n in names]
        return np.array(index), np.array([-1.0 if n in flipped else 1.0 for n in names])
    return maps(q_names), maps(lam_names), maps(r_names)


#: the built-ins that are their own mirror image but for the castors named (four_wheel_both's castors are
#: canted the same way, as pushing from one side needs, so only their cants and banks break the symmetry;
#: spring_castor's centre castor f1 is canted)
MIRROR_SYMMETRIC = {"thesis": (), "four_wheel_both": ("f1", "f2"), "spring_castor": ("f1",)}


def _check_mirror(m, draws, rng, partners, tol):
    (iq, sq), (il, sl), (ir, sr) = _mirror_maps(m, partners)
    for v, p in draws:
        p_m = m.layouts["p"].pack(mirror_values(v, partners))
        q, qd = random_state(rng, m, v)
        q_m, qd_m = (sq * np.asarray(q).ravel())[iq], (sq * np.asarray(qd).ravel())[iq]
        qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
        qdd_m, lam_m = (x.full().ravel() for x in m["rhs"](q_m, qd_m, p_m))
        assert relative_error(qdd_m, (sq * qdd)[iq]) <= tol
        assert relative_error(lam_m, (sl * lam)[il]) <= tol
        r, r_m = m["reactions"](q, qd, p).full().ravel(), m["reactions"](q_m, qd_m, p_m).full().ravel()
        assert relative_error(r_m, (sr * r)[ir]) <= tol


@pytest.mark.heavy
def test_mirror_symmetry(rng, case, draws):
    """The mirrored chair (every component's mount, cant, bank and lateral trail mirrored in place; push
    point, G's b_G, curvature and free moment too) in the mirrored state has the mirrored accelerations,
    multipliers and reactions, to 1e-12."""
    chair, m = case
    _check_mirror(m, draws, rng, {c.name: c.name for c in chair.components}, 1e-12)


@pytest.mark.heavy
@pytest.mark.parametrize("name", sorted(MIRROR_SYMMETRIC))
def test_mirror_symmetric_builtins_are_their_own_mirror_image(rng, name):
    """thesis, four_wheel_both (but for its castors' common cant) and spring_castor (but for its canted
    centre castor f1) are their own mirror image with the components across the centre line swapped: at
    their own design with the use (and those castors' cant and bank) mirrored, the model, with the partners'
    coordinates and multipliers swapped, gives the mirrored motion. To 1e-11 rather than 1e-12 (measured: 1.3e-12):
    the swapped castors are
    eliminated in the other order in the model's symbolic solve, so the two results round differently (by
    cond * eps; mirrored in place, they agree bit for bit)."""
    chair = builtin(name)
    partners = _partners(chair)
    base = dict(zip(chair.p_layout().names, chair.to_vector()))
    mirrored = mirror_values(base, partners)
    own = {n for n in base if n.rpartition(".")[0] in MIRROR_SYMMETRIC[name]}
    assert all(mirrored[n] == base[n] for n in base if n not in own | {"b_P", "kappa", "M_P"})
    assert {n for n in base if mirrored[n] != base[n]} - {"b_P", "kappa", "M_P"} == {
        n for n in own if n.endswith((".phi_x", ".sigma")) and base[n] != 0}
    for caregiver in ("constraint", "free"):
        m = chair_model(chair.structure, caregiver)
        use = [base | {"v_wc": rng.uniform(0.3, 1.2), "kappa": rng.uniform(-1, 1), "F_P": rng.uniform(-20, 20),
                       "M_P": rng.uniform(-5, 5), "b_P": rng.uniform(-0.3, 0.3)} for _ in range(2)]
        _check_mirror(m, [(v, m.layouts["p"].pack(v)) for v in use], rng, partners, 1e-11)


def test_four_wheel_is_not_its_own_mirror_image():
    """four_wheel's modified f1 and upright f2 are partners across the centre line but not alike."""
    chair = builtin("four_wheel")
    base = dict(zip(chair.p_layout().names, chair.to_vector()))
    mirrored = mirror_values(base, _partners(chair))
    assert mirrored["f2.phi_y"] != base["f2.phi_y"]


# --- constraint Jacobians -----------------------------------------------------------------------------------
def test_constraint_jacobians_are_those_of_the_constraints(rng, case, draws):
    """C_q and Cqq_qd against the constraint residuals C by CasADi's algorithmic differentiation of the
    Function C (not the model's expressions), to 1e-12: the holonomic rows' C_q = dC_h/dq; the nonholonomic
    rows are affine in q_dot with C_q = dC_nh/dq_dot, C_nh(q, qd) - C_nh(q, 0) = C_q qd exactly; and
    Cqq_qd = the derivative of C_q qd along q_dot at fixed q_dot (A.121)."""
    chair, m = case
    n_h = m.system.n_h
    q, qd, p = (ca.MX.sym(k, n) for k, n in (("q", m.q.numel()), ("qd", m.q.numel()), ("p", m.p.numel())))
    C = m["C"](q, qd, p)
    C_q_h = ca.jacobian(C[:n_h], q)
    C_q_nh = ca.jacobian(C[n_h:], qd)
    rate = ca.vertcat(C_q_h @ qd, C[n_h:] - m["C"](q, ca.DM.zeros(m.q.numel()), p)[n_h:])   # C_q qd
    check = ca.Function("check", [q, qd, p], [ca.vertcat(C_q_h, C_q_nh), rate, ca.jtimes(rate, q, qd)])
    for v, pv in draws:
        qv, qdv = random_state(rng, m, v)
        C_q, C_q_qd, Cqq = check(qv, qdv, pv)
        C_q_model = m["C_q"](qv, pv)
        assert relative_error(C_q, C_q_model) <= 1e-12
        assert relative_error(C_q_qd, C_q_model @ qdv) <= 1e-12
        assert relative_error(Cqq, m["Cqq_qd"](qv, qdv, pv)) <= 1e-12
