"""Write tests/data/thesis_regression.json: the thesis model's values before the model was rebuilt from
components (issue 10). Run from the repository root: ``python tests/data/make_thesis_regression.py``.

It stores, for 5 seeded random designs (castor masses and inertias, tyre crown radius r_c > 0, bank,
cant, rake, lateral trail) and one random state each, the full EoM set (M_bar, f, C, C_q, Cqq_qd and the
rhs q_dd, lambda) of the model variants caregiver constraint/free x rolling exact/thesis, method tmt;
and the steady states (SteadyState.as_json) of Table II and of a design with masses and a torus tyre at
three curvatures. tests/test_chair_model.py compares today's model with these numbers to 1e-12.
"""
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from castor_casadi.steady import thesis as steady_state  # noqa: E402
from castor_casadi.model import model  # noqa: E402
from castor_casadi.parameters import Parameters  # noqa: E402

SEED = 20261215
CURVATURES = (0.0, 0.5, -1.0)
FUNCTIONS = {"M_bar": ("q", "p"), "f": ("q", "qd", "p"), "C": ("q", "qd", "p"), "C_q": ("q", "p"),
             "Cqq_qd": ("q", "qd", "p"), "rhs": ("q", "qd", "p")}


def design(rng) -> Parameters:
    return Parameters.table_ii(
        phi_x=rng.uniform(-0.2, 0.2), phi_y=rng.uniform(-0.2, 0.2), sigma=rng.uniform(-0.2, 0.2),
        L_ex=rng.uniform(0.03, 0.08), L_ey=rng.uniform(-0.02, 0.02), L_df=rng.uniform(0.1, 0.25),
        r_w=rng.uniform(0.06, 0.12), r_c=rng.uniform(0.002, 0.02), a_f1=rng.uniform(0.3, 0.6),
        b_f1=rng.uniform(-0.05, 0.05), b_r1=rng.uniform(0.2, 0.35), r_r=rng.uniform(0.2, 0.35),
        a_P=rng.uniform(-0.3, 0.1), b_P=rng.uniform(-0.3, 0.3),
        P_f=rng.uniform(0.1, 0.6), v_wc=rng.choice([-1, 1]) * rng.uniform(0.3, 1.2),
        r_turn=rng.choice([-1, 1]) * rng.uniform(1.0, 20.0), F_P=rng.uniform(-20, 20),
        M_P=rng.uniform(-5, 5), I_B3_G=rng.uniform(2, 10), m_wc=rng.uniform(50, 120),
        f_rf=rng.uniform(0.01, 0.04), f_rr=rng.uniform(0.002, 0.02),
        m_w=rng.uniform(0.2, 2), m_f=rng.uniform(0.2, 2), I_w_s=rng.uniform(1e-3, 1e-2),
        I_w_d=rng.uniform(5e-4, 5e-3), I_f1=rng.uniform(1e-4, 5e-3),
        I_f2=rng.uniform(1e-4, 5e-3), I_f3=rng.uniform(1e-4, 5e-3))


def state(rng):
    q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi, 3), [rng.uniform(-0.35, -0.2)]])
    qd = np.concatenate([rng.uniform(-1.5, 1.5, 2), rng.uniform(-1, 1, 1), rng.uniform(-15, 15, 1),
                         rng.uniform(-3, 3, 1), rng.uniform(-0.2, 0.2, 1)])
    return q, qd


def as_list(x):
    return np.asarray(x, float).tolist()


def main():
    rng = np.random.default_rng(SEED)
    cases = []
    for _ in range(5):
        params = design(rng)
        q, qd = state(rng)
        p = params.to_vector()
        values = {}
        for caregiver in ("constraint", "free"):
            for rolling in ("exact", "thesis"):
                m = model(caregiver, rolling, "tmt")
                args = {"q": q, "qd": qd, "p": p}
                out = {}
                for name, ins in FUNCTIONS.items():
                    res = m[name](*(args[i] for i in ins))
                    if name == "rhs":
                        out["qdd"], out["lam"] = as_list(res[0]), as_list(res[1])
                    else:
                        out[name] = as_list(res)
                values[f"{caregiver}/{rolling}/tmt"] = out
        cases.append({"params": params.as_dict(), "q": q.tolist(), "qd": qd.tolist(), "values": values})
    steady = []
    masses = Parameters.table_ii(m_w=1.0, m_f=0.8, I_w_s=5e-3, I_w_d=2.5e-3, I_f1=1e-3, I_f2=2e-3,
                                 I_f3=1.5e-3, r_c=0.012, phi_x=0.12, phi_y=0.05, sigma=0.03, L_ey=0.004)
    for name, params in (("table_ii", Parameters.table_ii()), ("masses_torus", masses)):
        for kappa in CURVATURES:
            s = steady_state.solve_steady(params, kappa=kappa)
            out = {k: v for k, v in s.as_json().items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
            steady.append({"design": name, "params": params.as_dict(), "kappa": kappa, "outputs": out,
                           "branch": s.branch, "stable": s.stable})
    data = {"doc": __doc__.strip(), "seed": SEED, "eom": cases, "steady": steady}
    target = ROOT / "tests" / "data" / "thesis_regression.json"
    target.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
