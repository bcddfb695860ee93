"""Kinematics of the thesis's wheelchair with one non-upright castor (thesis Appendix A), in CasADi SX.

The formulas live in the components (castor_casadi.mechanics.components: chair_body, castor); this module
keeps the thesis-shaped view of them: `Kinematics`, the points, triads and velocities of one castor of an
assembled chair (`kinematics_of`); those of the thesis chair for given q, qd and parameters are
`castor_casadi.bindings.castor_kinematics`. The coordinates' names and units are the layout's
(castor_casadi.layout.Q), the rotations castor_casadi.mechanics.frames', the contact point
castor_casadi.mechanics.wheel's.

Conventions (docs/conventions.md): inertial triad N with z down; n is the ground normal pointing up;
rotation matrices ``R_XY`` map components in triad Y to components in triad X (``^X R_Y``).
Generalized coordinates (Eq. 2), in this order::

    q = (x_B, y_B, zeta_z, theta, delta, z_D)

Errata applied (docs/errata.md): A.4 is a rotation about r_1 (not the 3-axis); A.5 is the wheel relative
to the fork (not to R) with the sign that makes theta_dot > 0 roll forward; A.21 starts at F.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from . import system

__all__ = ["Kinematics", "kinematics_of"]


@dataclass(frozen=True)
class Kinematics:
    """Rotations, points, unit vectors and velocities of the thesis chair, all in N components."""
    q: ca.SX
    qd: ca.SX
    R_NB: ca.SX
    R_ND: ca.SX
    R_NR: ca.SX
    R_NF: ca.SX
    R_NW: ca.SX
    r_B: ca.SX
    r_G: ca.SX
    r_D: ca.SX
    r_F: ca.SX
    r_A: ca.SX
    r_C: ca.SX
    r_T: ca.SX
    n: ca.SX
    s: ca.SX
    l: ca.SX
    t: ca.SX
    d3: ca.SX
    b1: ca.SX
    b2: ca.SX
    b3: ca.SX
    omega_B: ca.SX
    omega_F: ca.SX
    omega_W: ca.SX
    v_contact_material: ca.SX

    def velocity(self, r):
        """Eq. A.30: r_dot = Jacobian(r, q) q_dot (`mechanics.system.velocity`)."""
        return system.velocity(r, self.q, self.qd)


def kinematics_of(system, castor: str) -> Kinematics:
    """The `Kinematics` of an assembled chair with one castor (the chair body named ``body``); r_B is B at
    the height of the first fixed wheel's axle (A.18)."""
    body, c = system["body"], system[castor]
    return Kinematics(
        q=system.q, qd=system.qd, R_NB=body["R_NB"], R_ND=c["R_ND"], R_NR=c["R_NR"], R_NF=c["R_NF"],
        R_NW=c["R_NW"], r_B=body["r_B"], r_G=body["r_G"], r_D=c["r_D"], r_F=c["r_F"], r_A=c["r_A"],
        r_C=c["r_C"], r_T=c["r_T"], n=c["n"], s=c["s"], l=c["l"], t=c["t"], d3=c["d3"], b1=body["b1"],
        b2=body["b2"], b3=body["b3"], omega_B=body["omega_B"], omega_F=c["omega_F"], omega_W=c["omega_W"],
        v_contact_material=c["v_material"])
