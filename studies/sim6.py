"""Simulation 6 of Table III: the weight distribution (thesis Figs. 8f and 12).

Objectives: F_t, F_P and M'_-P (split into the terms of Eqs. 15 and 21) and b_P against the
curvature for several fractions of the weight on the castor (a_G = a_f1 P_f, Eq. 8).

States (generalized coordinates, Eq. 2; uniform-motion mode with the caregiver as a constraint):
    x_B, y_B [m]        position of B (rear-axle centre) in N
    zeta_z [rad]        yaw of the chair
    theta [rad]         castor wheel spin angle
    delta [rad]         castor swivel angle
    z_D [m]             height of the castor connection D (z down)
and their rates; in steady state delta and z_D are constant and (v_wc, v_wc/r_turn) is imposed.

Fixed parameters: Table II (r_w = 0.095 m, r_r = 0.28 m, L_ex = 0.05 m, L_ey = 0 m, L_df = 0.175 m,
    sigma = 0 rad, phi_y = 0 rad, a_f1 = 0.44 m, b_f1 = 0 m, b_r1 = 0.28 m, a_P = -0.1 m,
    m_wc = 1000/9.81 kg, massless castor, g = 9.81 m/s^2, v_wc = 0.8 m/s, P_f = 1/3, b_P = 0.283 m),
    on both floors of Table I (hard: f_rf = 0.02, f_rr = 0.005; carpet: f_rf = 0.035, f_rr = 0.015)
    (the free parameters below replace their Table II values).

Free parameters:
    kappa = 1/r_turn [1/m]  -1 to 1 (x axis)
    P_f [-]                 0 to 1 (lines)
    phi_x [rad]             0 and 0.1 (Section V-A; Figs. 8 and 10-12 use 0.1)

Usage: python studies/sim6.py [--out DIR] [--coarse]   (default output castor_out/study)
"""
from castor_casadi.studies import main

if __name__ == "__main__":
    raise SystemExit(main("sim6"))
