"""A castor (thesis Appendix A): a fork swivelling about the axis d3 through the mount D and a wheel with a
torus tyre, on a vertical slider at the mount (coordinate z_D along b3) that carries a constant load
(shares mode) or a spring and damper to the chair (springs mode; `support.slider_loads`).

Coordinates theta (wheel rotation, positive rolls forward), delta (swivel), z_D; bodies fork (m_f at F,
principal inertias I_f1..3 in F) and wheel (m_w at A, axisymmetric I_w_s, I_w_d); loads: the slider's
load (a constant share m_wc g down at D, Eq. 6, or the spring), gravity on fork and wheel (Eqs. 46, 47; in
the floor's frame, `mechanics.floor`), rolling resistance along l at the contact (Eq. 10, f_rf times the
contact's normal load: the slider's load plus the normal component of the castor's weight, opposing the
wheel's own rolling); constraints: contact (Eq. 39) and no slip
along l (exact: the material contact point; "thesis": Eq. 40 as printed) and t (Eq. 41); the optional
viscous swivel damping c_delta (not in the thesis): a moment -c_delta delta_dot d3 on the fork and
+c_delta delta_dot d3 on the chair (power -c_delta delta_dot^2).

Errata applied (docs/errata.md): A.4 is a rotation about r_1; A.5 is the wheel relative to the fork with
the sign that makes theta_dot > 0 roll forward; A.21 starts at F.
"""
from __future__ import annotations

import casadi as ca

from ...chair.components import RIGID, Compliance
from ...layout import COMPLIANCE_Q, LAMBDA, Q
from .. import steered, wheel
from ..floor import Gravity
from ..frames import UP, vec
from ..parts import Body, Constraint, Force, Moment, Part, RateEquation, constant_force, renamed
from .chair_body import chair_point
from .support import slider_loads

#: a castor's own parameters (besides its load share): mount (a_f, b_f) on the chair, geometry, tyre,
#: masses and inertias (thesis symbols; a_f, b_f are the thesis's a_f1, b_f1 of that castor) and the swivel
#: damping c_delta (not in the thesis)
CASTOR_KEYS = ("a_f", "b_f", "phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df", "r_w", "r_c", "m_f", "m_w",
               "I_w_s", "I_w_d", "I_f1", "I_f2", "I_f3", "c_delta")
ROLLING_MODES = ("exact", "thesis")
_MULTIPLIERS = LAMBDA["constraint"]


class Castor:
    """Parameters: CASTOR_KEYS, m_wc, g, f_rf, the floor's (`floor.FLOOR_KEYS`; absent: level) and the
    support's (``share``; or ``k``, ``c``, ``dz``). ``suffix`` is appended to the names of its coordinates
    and multipliers (``""`` for a chair with one castor); ``support`` is "share" or "spring"
    (`support.SUPPORTS`)."""

    def __init__(self, name: str, P, suffix: str = "", rolling: str = "exact", chair: str = "body",
                 support: str = "share", compliance: Compliance = RIGID):
        if rolling not in ROLLING_MODES:
            raise ValueError(f"rolling = {rolling!r}; allowed: {', '.join(ROLLING_MODES)}")
        self.name, self.P, self.suffix, self.rolling, self.chair = name, P, suffix, rolling, chair
        self.support, self.compliance = support, compliance
        doc = f" (castor {name})" if suffix else ""
        extra = (("y_D",) if compliance.mount == "sprung" else ()) + (
            ("J_t",) if compliance.tyre == "relaxing" else ())
        self.coordinates = tuple(renamed(Q[n], suffix, doc) for n in ("theta", "delta", "z_D")) + tuple(
            renamed(COMPLIANCE_Q[n], suffix, doc) for n in extra)
        rows = ("normal", "longitudinal") + (("tangent",) if compliance.tyre == "rolling" else ())
        self.entries = {n: renamed(_MULTIPLIERS[n], suffix, doc) for n in rows}

    def reference_z_D(self):
        """z_D with the chair level at the reference pose, delta = 0 and the wheel on the ground."""
        P = self.P
        fork_axis = steered.steered_axis(ca.SX.eye(3), vec(0, 0, 0), vec(0, 0, 0), 0, 0, P)
        r_C = wheel.contact(fork_axis.r_A, fork_axis.R_NF[:, 1], UP, P["r_w"], P["r_c"])[0]
        return -r_C[2]

    def initial(self, v_wc) -> tuple[dict, dict]:
        """Table II's start (Section V-A), before projection: z_D = -r_w - L_df, rolling at v_wc / r_w."""
        theta, _, z_D = (e.name for e in self.coordinates[:3])
        return {z_D: -self.P["r_w"] - self.P["L_df"]}, {theta: v_wc / self.P["r_w"]}

    def build(self, state) -> Part:
        P, chair, cm = self.P, state.parts[self.chair], self.compliance
        theta, delta, z_D = (state.q[e.name] for e in self.coordinates[:3])
        theta_dot, delta_dot, z_D_dot = (state.qd[e.name] for e in self.coordinates[:3])
        # a sprung mount: D slides y_D along b2 from its place (a_f, b_f), the vertical slider riding on it
        mount = (P["a_f"], P["b_f"] + state.q[self.coordinates[3].name]) if cm.mount == "sprung" else (
            P["a_f"], P["b_f"])
        r_D = chair_point(chair, *mount, z_D)                                   # A.19
        # A.2-A.4, A.20, A.21 (the fork on its axis; mechanics.steered, shared with the bicycle) and
        # A.5, A.11-A.14, A.22, A.23 (the wheel on the fork; mechanics.wheel); angular velocities: the
        # relative rates added along the chain B -> R (swivel about d3) -> F (sigma is constant) -> W
        # (spin -theta_dot about s, since R_FW = Ry(theta)^T); equal to A.31-A.34
        fork_axis = steered.steered_axis(chair["R_NB"], chair["omega_B"], r_D, delta, delta_dot, P)
        R_ND, R_NR, R_NF, r_F, r_A = fork_axis.R_ND, fork_axis.R_NR, fork_axis.R_NF, fork_axis.r_F, fork_axis.r_A
        omega_F = fork_axis.omega_F
        rw = wheel.rolling_wheel(R_NF, omega_F, r_A, state.velocity(r_A), theta, theta_dot, P["r_w"], P["r_c"])
        R_NW, n, s, l, t, r_C, omega_W, v_material = rw.R_NW, rw.n, rw.s, rw.l, rw.t, rw.r_C, rw.omega, rw.v_material
        r_T = r_A + R_NW @ vec(0, 0, P["r_w"])                                 # A.24
        v_C = state.velocity(r_C)

        z_ref = self.reference_z_D() if self.support == "spring" else None
        load, F_B3_D = slider_loads(self.support, P, chair, mount, r_D, z_D, z_D_dot, z_ref)
        # Eq. 10 on the contact's normal load: the slider's load plus the castor's own weight (the contact
        # force of every steady state of a shares chair; docs/physics.md, section 4)
        gravity = Gravity(P)
        F_n = F_B3_D + gravity.normal(P["m_f"] + P["m_w"])
        F_l = -ca.sign(theta_dot) * F_n * P["f_rf"]                             # Eq. 10
        longitudinal, tangent = rw.no_slip(v_C)                                 # Eqs. 40 (exact), 41
        if self.rolling == "thesis":
            longitudinal = ca.dot(v_C, l) - theta_dot * P["r_w"]                # Eq. 40 as printed
        e = self.entries
        # the fork's centre of mass a_fc behind the swivel axis along its trail direction -f1 (at F: a_fc = 0)
        r_Gf = r_F - P["a_fc"] * R_NF[:, 0] if cm.fork_offset else r_F
        fork = Body("fork", P["m_f"], ca.diag(vec(P["I_f1"], P["I_f2"], P["I_f3"])), R_NF, r_Gf, omega_F)
        moments = ()
        if not (isinstance(P["c_delta"], (int, float)) and P["c_delta"] == 0):    # bound 0: no moment at all
            M_swivel = -P["c_delta"] * delta_dot * R_ND[:, 2]                     # about d3
            moments = (Moment("swivel_damping", M_swivel, omega_F),
                       Moment("swivel_damping_reaction", -M_swivel, chair["omega_B"]))
        tyre = Body("wheel", P["m_w"], wheel.axisymmetric_inertia(P["I_w_s"], P["I_w_d"]), R_NW, r_A, omega_W)
        compliant = self._compliances(state, chair, r_D, r_C, v_C, l, t)
        lateral = () if cm.tyre != "rolling" else (Constraint(e["tangent"].name, tangent, e["tangent"]),)  # 41
        return Part(
            self.name, self.coordinates, bodies=(fork, tyre),
            forces=(*load,
                    constant_force("fork_gravity", gravity.weight(P["m_f"]), r_Gf),
                    constant_force("wheel_gravity", gravity.weight(P["m_w"]), r_A),
                    Force("rolling_resistance", F_l * l, r_C), *compliant["forces"]),
            moments=moments,
            holonomic=(Constraint(e["normal"].name, ca.dot(r_C, n), e["normal"]),),             # Eq. 39
            nonholonomic=(Constraint(e["longitudinal"].name, longitudinal, e["longitudinal"]),  # Eq. 40
                          *lateral),
            rates=compliant["rates"],
            outputs=dict(R_ND=R_ND, R_NR=R_NR, R_NF=R_NF, R_NW=R_NW, r_D=r_D, r_F=r_F, r_A=r_A, r_C=r_C,
                         r_T=r_T, n=n, s=s, l=l, t=t, d3=R_ND[:, 2], omega_F=omega_F, omega_W=omega_W,
                         v_material=v_material, F_l=F_l, F_B3_D=F_B3_D, **compliant["outputs"]))

    def _compliances(self, state, chair, r_D, r_C, v_C, l, t) -> dict:
        """The forces, rate equations and outputs of the castor's compliances (docs/stability.md, "Tyres
        and mounts"):

        - a slipping tyre: instead of Eq. 41, a lateral force F_t t at the contact point r_C, the linear
          tyre F_t = -C_alpha sin(alpha) with alpha the slip angle of r_C's velocity against l
          (sin(alpha) = v_C . t / |v_C|); a relaxing tyre (sigma_r > 0): the first-order lag
          sigma_r dF_t/dt + |v_C| F_t = -C_alpha v_C . t, i.e. (sigma_r / |v_C|) dF_t/dt + F_t =
          -C_alpha sin(alpha), with F_t = J_t_dot a state (`parts.RateEquation`, inertia sigma_r / C_alpha:
          the tyre's lateral spring C_alpha / sigma_r storing sigma_r F_t^2 / (2 C_alpha), its slip a damper
          dissipating |v_C| F_t^2 / C_alpha);
        - a sprung mount: a spring k_lat and damper c_lat along b2 between the chair (at D's place with
          y_D = 0) and D, force -(k_lat y_D + c_lat y_D_dot) b2 on the castor, the opposite on the chair."""
        P, cm, out = self.P, self.compliance, {"forces": (), "rates": (), "outputs": {}}
        if cm.tyre != "rolling":
            v_l, v_t = ca.dot(v_C, l), ca.dot(v_C, t)
            speed = ca.sqrt(v_l ** 2 + v_t ** 2)                           # |v_C| (v_C . n = 0 on the ground)
            if cm.tyre == "relaxing":
                J = self.coordinates[-1].name
                F_t = state.qd[J]
                out["rates"] = (RateEquation("tyre_relaxation", J, P["sigma_r"] / P["C_alpha"],
                                             -v_t - speed * F_t / P["C_alpha"]),)
            else:
                F_t = -P["C_alpha"] * v_t / speed
            out["forces"] = (Force("tyre_lateral", F_t * t, r_C),)
            out["outputs"] = {"F_t": F_t, "alpha": ca.asin(v_t / speed)}
        if cm.mount == "sprung":
            y, y_dot = (q[self.coordinates[3].name] for q in (state.q, state.qd))
            b2, z_D = chair["b2"], state.q[self.coordinates[2].name]
            place = chair_point(chair, P["a_f"], P["b_f"], z_D)                 # D's place on the chair
            F_spring, F_damper = -P["k_lat"] * y, -P["c_lat"] * y_dot
            out["forces"] += (Force("mount_spring", F_spring * b2, r_D, potential=0.5 * P["k_lat"] * y ** 2),
                              Force("mount_spring_reaction", -F_spring * b2, place, potential=0),
                              Force("mount_damper", F_damper * b2, r_D),
                              Force("mount_damper_reaction", -F_damper * b2, place))
            out["outputs"] |= {"F_mount": F_spring + F_damper}
        return out
