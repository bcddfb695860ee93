/* codegen/generate.py: CasADi 3.8.2, text sha256 0dd0ed1b2b3d9f558beacc36fcbbd2bb6fa4a09c16dba95ea9112136eafa217f */
#ifndef CASTOR_MODEL_H
#define CASTOR_MODEL_H

/* castor_model: a wheelchair with one non-upright castor wheel (Eqs. 48, 51, 54-56 and the exact
 * steady state), generated from the castor_casadi CasADi model. Every function takes the parameter
 * vector p (layout CASTOR_P_* below, as castor_casadi.parameters.P_NAMES and docs/conventions.md).
 *
 * Functions (inputs) -> (outputs); [n] a dense column, [n x m, k nz] a sparse matrix:
 *   castor_M_bar: (q[6], p[32]) -> (M_bar[6x6])
 *       generalized mass matrix M_bar (Eq. 48); sz_arg 2, sz_res 1, sz_iw 0, sz_w 0
 *   castor_C_q: (q[6], p[32]) -> (C_q[6x6, 17 nz])
 *       constraint Jacobian C_q (A.118), uniform-motion mode; sz_arg 2, sz_res 1, sz_iw 0, sz_w 0
 *   castor_f: (q[6], qd[6], p[32]) -> (f[6])
 *       generalized forces incl. convective terms f (Eq. 48); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_Cqq_qd: (q[6], qd[6], p[32]) -> (Cqq_qd[6])
 *       convective constraint term C_qq q_dot (A.121); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_eom_set: (q[6], qd[6], p[32]) -> (M_bar[6x6], C_q[6x6, 17 nz], f[6], Cqq_qd[6])
 *       the full EoM set M_bar, C_q, f, C_qq q_dot in one call (common subexpressions shared); sz_arg 3, sz_res 4, sz_iw 0, sz_w 0
 *   castor_C: (q[6], qd[6], p[32]) -> (C[6])
 *       constraint residuals (holonomic; nonholonomic), Eqs. 39-44; sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_reactions: (q[6], qd[6], p[32]) -> (F_t_F_P_M_prime_P[3])
 *       (F_t, F_P, M'_P), Eqs. 54-56; sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_rhs: (q[6], qd[6], p[32]) -> (qdd[6], lam[6])
 *       Eq. 51: q_dd and lambda (uniform-motion mode); sz_arg 3, sz_res 2, sz_iw 0, sz_w 0
 *   castor_free_rhs: (q[6], qd[6], p[32]) -> (qdd[6], lam[4])
 *       Eq. 51 with applied F_P, M_P: q_dd and lambda (4 multipliers); sz_arg 3, sz_res 2, sz_iw 0, sz_w 0
 *   castor_free_reactions: (q[6], qd[6], p[32]) -> (F_t_F_P_M_prime_P[3])
 *       (F_t, F_P, M'_P) with F_P, M_P applied; sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_project_q_step: (q[6], p[32]) -> (q_next[6], C_h[1])
 *       one Gauss-Newton step on the holonomic constraint (A.157) (uniform-motion mode); sz_arg 2, sz_res 2, sz_iw 0, sz_w 0
 *   castor_project_qd: (q[6], qd[6], p[32]) -> (qd_projected[6])
 *       least-norm velocity correction onto the constraints (A.160), applied twice (uniform-motion mode); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_violation: (q[6], qd[6], p[32]) -> (violation[1])
 *       max(|C_normal|, |C_q,normal qd|, max |C_nonholonomic|) (uniform-motion mode); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_free_project_q_step: (q[6], p[32]) -> (q_next[6], C_h[1])
 *       one Gauss-Newton step on the holonomic constraint (A.157) (free-input mode); sz_arg 2, sz_res 2, sz_iw 0, sz_w 0
 *   castor_free_project_qd: (q[6], qd[6], p[32]) -> (qd_projected[6])
 *       least-norm velocity correction onto the constraints (A.160), applied twice (free-input mode); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_free_violation: (q[6], qd[6], p[32]) -> (violation[1])
 *       max(|C_normal|, |C_q,normal qd|, max |C_nonholonomic|) (free-input mode); sz_arg 3, sz_res 1, sz_iw 0, sz_w 0
 *   castor_steady_residual: (w[9], p[32]) -> (residual[9])
 *       the nine steady-state equations (R_NAMES); sz_arg 2, sz_res 1, sz_iw 0, sz_w 0
 *   castor_steady_jacobian: (w[9], p[32]) -> (J[9x9, 30 nz])
 *       d residual / d w (9x9, sparse); sz_arg 2, sz_res 1, sz_iw 0, sz_w 0
 *   castor_steady_outputs: (w[9], p[32]) -> (outputs[26])
 *       steady-state outputs (OUT_NAMES) at a root w; sz_arg 2, sz_res 1, sz_iw 0, sz_w 0
 *   castor_steady_solve_behind: (p[32]) -> (w[9])
 *       steady root w, Newton from the wheel-behind-the-stem start; sz_arg 5, sz_res 4, sz_iw 0, sz_w 119
 *   castor_steady_solve_ahead: (p[32]) -> (w[9])
 *       steady root w, Newton from the wheel-ahead-of-the-stem start; sz_arg 5, sz_res 4, sz_iw 0, sz_w 119
 *   castor_steady_point_behind: (p[32]) -> (outputs[26])
 *       solve_behind + outputs; sz_arg 5, sz_res 4, sz_iw 0, sz_w 119
 *   castor_steady_point_ahead: (p[32]) -> (outputs[26])
 *       solve_ahead + outputs; sz_arg 5, sz_res 4, sz_iw 0, sz_w 119
 *
 * Calling convention (CasADi's, every function <name> above):
 *   int <name>(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
 *   arg[i] points to input i (dense inputs: all elements, in order), res[j] to a buffer for the
 *   NONZEROS of output j, or is 0 to skip that output; a null arg[i] means all zeros.
 *   The arg and res ARRAYS must have sz_arg and sz_res entries (the function uses the entries beyond
 *   n_in / n_out as scratch), iw and w must have sz_iw and sz_w elements: query them with
 *   <name>_work(&sz_arg, &sz_res, &sz_iw, &sz_w), or use the compile-time <name>_SZ_ARG, _SZ_RES,
 *   _SZ_IW, _SZ_W below (CASTOR_SZ_*_MAX cover every function). Pass mem = 0. Returns 0 on success.
 *   Outputs are column-compressed: <name>_sparsity_out(j) returns {nrow, ncol, colind[0..ncol],
 *   row[0..nnz-1]} (colind[0] = 0): the nonzeros of column c are res[j][colind[c] .. colind[c+1]-1],
 *   in rows row[colind[c] ..]. A dense output has the short form {nrow, ncol, 1} and is column-major.
 *   <name>_n_in(), _n_out(), _name_in(i), _name_out(i), _sparsity_in(i) describe the signature.
 *
 * Properties: plain C99 (needs only <math.h>); casadi_real is double (do not redefine it),
 * casadi_int is long long int; no dynamic memory, no mutable file-scope state (the only static
 * data are const tables): every function is reentrant and thread-safe when each thread passes its own
 * iw and w (and its own arg/res arrays). <name>_checkout/_release/_incref/_decref are no-ops.
 *
 * Embedding API (end of this header): castor_model_id(), parameter vectors of the built-in designs
 * (CASTOR_P_DEFAULT_HARD, ...), parameters by name (castor_p_index, castor_p_set, castor_p_name,
 * castor_p_unit, castor_p_check) and the solvers that return a castor_status: castor_steady,
 * castor_project, castor_free_project. Example: example.c. Build: CMakeLists.txt (find_package
 * castor_model, target castor::model), pkg-config castor_model, or the Makefile.
 * Docs: docs/generated_c.md of castor_casadi.
 */

/* Parameter vector p (castor_casadi.parameters.P_LAYOUT: the Table II fields with r_turn replaced
 * by kappa = 1/r_turn)
 */
#define CASTOR_N_P 32
#define CASTOR_P_R_W 0  /* r_w [m] */
#define CASTOR_P_R_C 1  /* r_c [m] */
#define CASTOR_P_R_R 2  /* r_r [m] */
#define CASTOR_P_L_EX 3  /* L_ex [m] */
#define CASTOR_P_L_EY 4  /* L_ey [m] */
#define CASTOR_P_L_DF 5  /* L_df [m] */
#define CASTOR_P_SIGMA 6  /* sigma [rad] */
#define CASTOR_P_PHI_X 7  /* phi_x [rad] */
#define CASTOR_P_PHI_Y 8  /* phi_y [rad] */
#define CASTOR_P_A_F1 9  /* a_f1 [m] */
#define CASTOR_P_B_F1 10  /* b_f1 [m] */
#define CASTOR_P_B_R1 11  /* b_r1 [m] */
#define CASTOR_P_A_P 12  /* a_P [m] */
#define CASTOR_P_M_WC 13  /* m_wc [kg] */
#define CASTOR_P_I_B3_G 14  /* I_B3_G [kg m^2] */
#define CASTOR_P_M_W 15  /* m_w [kg] */
#define CASTOR_P_M_F 16  /* m_f [kg] */
#define CASTOR_P_I_W_S 17  /* I_w_s [kg m^2] */
#define CASTOR_P_I_W_D 18  /* I_w_d [kg m^2] */
#define CASTOR_P_I_F1 19  /* I_f1 [kg m^2] */
#define CASTOR_P_I_F2 20  /* I_f2 [kg m^2] */
#define CASTOR_P_I_F3 21  /* I_f3 [kg m^2] */
#define CASTOR_P_F_RF 22  /* f_rf [-] */
#define CASTOR_P_F_RR 23  /* f_rr [-] */
#define CASTOR_P_G 24  /* g [m/s^2] */
#define CASTOR_P_MU 25  /* mu [-] */
#define CASTOR_P_V_WC 26  /* v_wc [m/s] */
#define CASTOR_P_KAPPA 27  /* kappa [1/m] */
#define CASTOR_P_P_F 28  /* P_f [-] */
#define CASTOR_P_B_P 29  /* b_P [m] */
#define CASTOR_P_F_P 30  /* F_P [N] */
#define CASTOR_P_M_P 31  /* M_P [N m] */

/* Generalized coordinates q (Eq. 2; castor_casadi.layout.Q); q_dot and q_dd use the same layout,
 * in units per second and per second squared
 */
#define CASTOR_N_Q 6
#define CASTOR_Q_X_B 0  /* x_B [m] */
#define CASTOR_Q_Y_B 1  /* y_B [m] */
#define CASTOR_Q_ZETA_Z 2  /* zeta_z [rad] */
#define CASTOR_Q_THETA 3  /* theta [rad] */
#define CASTOR_Q_DELTA 4  /* delta [rad] */
#define CASTOR_Q_Z_D 5  /* z_D [m] */

/* Multipliers lambda (Eq. 48) of the uniform-motion mode (castor_rhs); the free-input mode
 * (castor_free_rhs) has the first CASTOR_FREE_N_LAMBDA of them. Constraint force on the system
 * -C_q^T lambda: F_t = -lambda_tangent, F_n = -lambda_normal, F_P = -lambda_fixed_velocity, M'_P =
 * -lambda_fixed_rotation (Eqs. 54-56)
 */
#define CASTOR_N_LAMBDA 6
#define CASTOR_LAMBDA_NORMAL 0  /* normal [N] */
#define CASTOR_LAMBDA_LONGITUDINAL 1  /* longitudinal [N] */
#define CASTOR_LAMBDA_TANGENT 2  /* tangent [N] */
#define CASTOR_LAMBDA_B_TANGENT 3  /* B_tangent [N] */
#define CASTOR_LAMBDA_FIXED_VELOCITY 4  /* fixed_velocity [N] */
#define CASTOR_LAMBDA_FIXED_ROTATION 5  /* fixed_rotation [N m] */

#define CASTOR_FREE_N_LAMBDA 4

/* Output of castor_reactions / castor_free_reactions (castor_casadi.layout.REACTION) */
#define CASTOR_N_REACTION 3
#define CASTOR_REACTION_F_T 0  /* F_t [N] */
#define CASTOR_REACTION_F_P 1  /* F_P [N] */
#define CASTOR_REACTION_M_PRIME_P 2  /* M_prime_P [N m] */

/* Steady-state unknowns w (castor_casadi.layout.W): delta, z_D, theta_dot and the multipliers
 * lambda of the uniform-motion mode
 */
#define CASTOR_N_W 9
#define CASTOR_W_DELTA 0  /* delta [rad] */
#define CASTOR_W_Z_D 1  /* z_D [m] */
#define CASTOR_W_THETA_DOT 2  /* theta_dot [rad/s] */
#define CASTOR_W_LAMBDA_NORMAL 3  /* lambda_normal [N] */
#define CASTOR_W_LAMBDA_LONGITUDINAL 4  /* lambda_longitudinal [N] */
#define CASTOR_W_LAMBDA_TANGENT 5  /* lambda_tangent [N] */
#define CASTOR_W_LAMBDA_B_TANGENT 6  /* lambda_B_tangent [N] */
#define CASTOR_W_LAMBDA_FIXED_VELOCITY 7  /* lambda_fixed_velocity [N] */
#define CASTOR_W_LAMBDA_FIXED_ROTATION 8  /* lambda_fixed_rotation [N m] */

/* Steady-state residuals (castor_casadi.layout.R; Eq. 48 rows divided by m_wc g) */
#define CASTOR_N_R 9
#define CASTOR_R_CONTACT 0  /* contact [m] */
#define CASTOR_R_NO_SLIP_L 1  /* no_slip_l [m/s] */
#define CASTOR_R_NO_SLIP_T 2  /* no_slip_t [m/s] */
#define CASTOR_R_EOM_X_B 3  /* eom_x_B [-] */
#define CASTOR_R_EOM_Y_B 4  /* eom_y_B [-] */
#define CASTOR_R_EOM_ZETA_Z 5  /* eom_zeta_z [m] */
#define CASTOR_R_EOM_THETA 6  /* eom_theta [m] */
#define CASTOR_R_EOM_DELTA 7  /* eom_delta [m] */
#define CASTOR_R_EOM_Z_D 8  /* eom_z_D [-] */

/* Steady-state outputs (castor_casadi.layout.OUT; signs in docs/conventions.md, symbols and
 * equations in docs/layouts.md). OUT_RESIDUAL is the max-norm of the scaled residual (NaN kept);
 * the raw castor_steady_solve_* / _point_* report no failure: use castor_steady, which returns a
 * status
 */
#define CASTOR_N_OUT 26
#define CASTOR_OUT_DELTA 0  /* delta [rad] */
#define CASTOR_OUT_Z_D 1  /* z_D [m] */
#define CASTOR_OUT_THETA_DOT 2  /* theta_dot [rad/s] */
#define CASTOR_OUT_F_T 3  /* F_t [N] */
#define CASTOR_OUT_F_L 4  /* F_l [N] */
#define CASTOR_OUT_F_N 5  /* F_n [N] */
#define CASTOR_OUT_F_P 6  /* F_P [N] */
#define CASTOR_OUT_M_PRIME_P 7  /* M_prime_P [N m] */
#define CASTOR_OUT_M_MINUS_P 8  /* M_minus_P [N m] */
#define CASTOR_OUT_F_REAR_LATERAL 9  /* F_rear_lateral [N] */
#define CASTOR_OUT_F_B1_D 10  /* F_B1_D [N] */
#define CASTOR_OUT_F_B2_D 11  /* F_B2_D [N] */
#define CASTOR_OUT_M_B3_D 12  /* M_B3_D [N m] */
#define CASTOR_OUT_F_P_INERTIAL 13  /* F_P_inertial [N] */
#define CASTOR_OUT_F_P_CASTOR 14  /* F_P_castor [N] */
#define CASTOR_OUT_F_P_REAR_ROLLING 15  /* F_P_rear_rolling [N] */
#define CASTOR_OUT_F_P_CASTOR_INERTIA 16  /* F_P_castor_inertia [N] */
#define CASTOR_OUT_M_B3_D_TERM 17  /* M_B3_D_term [N m] */
#define CASTOR_OUT_B_F1_F_B1_D_TERM 18  /* b_f1_F_B1_D_term [N m] */
#define CASTOR_OUT_A_F1_F_B2_D_TERM 19  /* a_f1_F_B2_D_term [N m] */
#define CASTOR_OUT_M_INERTIAL_TERM 20  /* M_inertial_term [N m] */
#define CASTOR_OUT_M_REAR_ROLLING_TERM 21  /* M_rear_rolling_term [N m] */
#define CASTOR_OUT_M_CASTOR_INERTIA_TERM 22  /* M_castor_inertia_term [N m] */
#define CASTOR_OUT_STABILITY 23  /* stability [1/s] */
#define CASTOR_OUT_TRAILING 24  /* trailing [m/s] */
#define CASTOR_OUT_RESIDUAL 25  /* residual [-] */

/* Largest work sizes over all functions */
#define CASTOR_SZ_ARG_MAX 5
#define CASTOR_SZ_RES_MAX 4
#define CASTOR_SZ_IW_MAX 0
#define CASTOR_SZ_W_MAX 119

/* This file was automatically generated by CasADi 3.8.2.
 *  It consists of: 
 *   1) content generated by CasADi runtime: not copyrighted
 *   2) template code copied from CasADi source: permissively licensed (MIT-0)
 *   3) user code: owned by the user
 *
 */
#ifdef __cplusplus
extern "C" {
#endif

#ifndef casadi_real
#define casadi_real double
#endif

#ifndef casadi_int
#define casadi_int long long int
#endif

int castor_M_bar(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_M_bar_checkout(void);
void castor_M_bar_release(int mem);
void castor_M_bar_incref(void);
void castor_M_bar_decref(void);
casadi_int castor_M_bar_n_in(void);
casadi_int castor_M_bar_n_out(void);
casadi_real castor_M_bar_default_in(casadi_int i);
const char* castor_M_bar_name_in(casadi_int i);
const char* castor_M_bar_name_out(casadi_int i);
const casadi_int* castor_M_bar_sparsity_in(casadi_int i);
const casadi_int* castor_M_bar_sparsity_out(casadi_int i);
int castor_M_bar_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_M_bar_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_M_bar_SZ_ARG 2
#define castor_M_bar_SZ_RES 1
#define castor_M_bar_SZ_IW 0
#define castor_M_bar_SZ_W 0
int castor_C_q(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_C_q_checkout(void);
void castor_C_q_release(int mem);
void castor_C_q_incref(void);
void castor_C_q_decref(void);
casadi_int castor_C_q_n_in(void);
casadi_int castor_C_q_n_out(void);
casadi_real castor_C_q_default_in(casadi_int i);
const char* castor_C_q_name_in(casadi_int i);
const char* castor_C_q_name_out(casadi_int i);
const casadi_int* castor_C_q_sparsity_in(casadi_int i);
const casadi_int* castor_C_q_sparsity_out(casadi_int i);
int castor_C_q_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_C_q_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_C_q_SZ_ARG 2
#define castor_C_q_SZ_RES 1
#define castor_C_q_SZ_IW 0
#define castor_C_q_SZ_W 0
int castor_f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_f_checkout(void);
void castor_f_release(int mem);
void castor_f_incref(void);
void castor_f_decref(void);
casadi_int castor_f_n_in(void);
casadi_int castor_f_n_out(void);
casadi_real castor_f_default_in(casadi_int i);
const char* castor_f_name_in(casadi_int i);
const char* castor_f_name_out(casadi_int i);
const casadi_int* castor_f_sparsity_in(casadi_int i);
const casadi_int* castor_f_sparsity_out(casadi_int i);
int castor_f_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_f_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_f_SZ_ARG 3
#define castor_f_SZ_RES 1
#define castor_f_SZ_IW 0
#define castor_f_SZ_W 0
int castor_Cqq_qd(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_Cqq_qd_checkout(void);
void castor_Cqq_qd_release(int mem);
void castor_Cqq_qd_incref(void);
void castor_Cqq_qd_decref(void);
casadi_int castor_Cqq_qd_n_in(void);
casadi_int castor_Cqq_qd_n_out(void);
casadi_real castor_Cqq_qd_default_in(casadi_int i);
const char* castor_Cqq_qd_name_in(casadi_int i);
const char* castor_Cqq_qd_name_out(casadi_int i);
const casadi_int* castor_Cqq_qd_sparsity_in(casadi_int i);
const casadi_int* castor_Cqq_qd_sparsity_out(casadi_int i);
int castor_Cqq_qd_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_Cqq_qd_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_Cqq_qd_SZ_ARG 3
#define castor_Cqq_qd_SZ_RES 1
#define castor_Cqq_qd_SZ_IW 0
#define castor_Cqq_qd_SZ_W 0
int castor_eom_set(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_eom_set_checkout(void);
void castor_eom_set_release(int mem);
void castor_eom_set_incref(void);
void castor_eom_set_decref(void);
casadi_int castor_eom_set_n_in(void);
casadi_int castor_eom_set_n_out(void);
casadi_real castor_eom_set_default_in(casadi_int i);
const char* castor_eom_set_name_in(casadi_int i);
const char* castor_eom_set_name_out(casadi_int i);
const casadi_int* castor_eom_set_sparsity_in(casadi_int i);
const casadi_int* castor_eom_set_sparsity_out(casadi_int i);
int castor_eom_set_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_eom_set_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_eom_set_SZ_ARG 3
#define castor_eom_set_SZ_RES 4
#define castor_eom_set_SZ_IW 0
#define castor_eom_set_SZ_W 0
int castor_C(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_C_checkout(void);
void castor_C_release(int mem);
void castor_C_incref(void);
void castor_C_decref(void);
casadi_int castor_C_n_in(void);
casadi_int castor_C_n_out(void);
casadi_real castor_C_default_in(casadi_int i);
const char* castor_C_name_in(casadi_int i);
const char* castor_C_name_out(casadi_int i);
const casadi_int* castor_C_sparsity_in(casadi_int i);
const casadi_int* castor_C_sparsity_out(casadi_int i);
int castor_C_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_C_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_C_SZ_ARG 3
#define castor_C_SZ_RES 1
#define castor_C_SZ_IW 0
#define castor_C_SZ_W 0
int castor_reactions(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_reactions_checkout(void);
void castor_reactions_release(int mem);
void castor_reactions_incref(void);
void castor_reactions_decref(void);
casadi_int castor_reactions_n_in(void);
casadi_int castor_reactions_n_out(void);
casadi_real castor_reactions_default_in(casadi_int i);
const char* castor_reactions_name_in(casadi_int i);
const char* castor_reactions_name_out(casadi_int i);
const casadi_int* castor_reactions_sparsity_in(casadi_int i);
const casadi_int* castor_reactions_sparsity_out(casadi_int i);
int castor_reactions_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_reactions_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_reactions_SZ_ARG 3
#define castor_reactions_SZ_RES 1
#define castor_reactions_SZ_IW 0
#define castor_reactions_SZ_W 0
int castor_rhs(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_rhs_checkout(void);
void castor_rhs_release(int mem);
void castor_rhs_incref(void);
void castor_rhs_decref(void);
casadi_int castor_rhs_n_in(void);
casadi_int castor_rhs_n_out(void);
casadi_real castor_rhs_default_in(casadi_int i);
const char* castor_rhs_name_in(casadi_int i);
const char* castor_rhs_name_out(casadi_int i);
const casadi_int* castor_rhs_sparsity_in(casadi_int i);
const casadi_int* castor_rhs_sparsity_out(casadi_int i);
int castor_rhs_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_rhs_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_rhs_SZ_ARG 3
#define castor_rhs_SZ_RES 2
#define castor_rhs_SZ_IW 0
#define castor_rhs_SZ_W 0
int castor_free_rhs(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_free_rhs_checkout(void);
void castor_free_rhs_release(int mem);
void castor_free_rhs_incref(void);
void castor_free_rhs_decref(void);
casadi_int castor_free_rhs_n_in(void);
casadi_int castor_free_rhs_n_out(void);
casadi_real castor_free_rhs_default_in(casadi_int i);
const char* castor_free_rhs_name_in(casadi_int i);
const char* castor_free_rhs_name_out(casadi_int i);
const casadi_int* castor_free_rhs_sparsity_in(casadi_int i);
const casadi_int* castor_free_rhs_sparsity_out(casadi_int i);
int castor_free_rhs_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_free_rhs_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_free_rhs_SZ_ARG 3
#define castor_free_rhs_SZ_RES 2
#define castor_free_rhs_SZ_IW 0
#define castor_free_rhs_SZ_W 0
int castor_free_reactions(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_free_reactions_checkout(void);
void castor_free_reactions_release(int mem);
void castor_free_reactions_incref(void);
void castor_free_reactions_decref(void);
casadi_int castor_free_reactions_n_in(void);
casadi_int castor_free_reactions_n_out(void);
casadi_real castor_free_reactions_default_in(casadi_int i);
const char* castor_free_reactions_name_in(casadi_int i);
const char* castor_free_reactions_name_out(casadi_int i);
const casadi_int* castor_free_reactions_sparsity_in(casadi_int i);
const casadi_int* castor_free_reactions_sparsity_out(casadi_int i);
int castor_free_reactions_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_free_reactions_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_free_reactions_SZ_ARG 3
#define castor_free_reactions_SZ_RES 1
#define castor_free_reactions_SZ_IW 0
#define castor_free_reactions_SZ_W 0
int castor_project_q_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_project_q_step_checkout(void);
void castor_project_q_step_release(int mem);
void castor_project_q_step_incref(void);
void castor_project_q_step_decref(void);
casadi_int castor_project_q_step_n_in(void);
casadi_int castor_project_q_step_n_out(void);
casadi_real castor_project_q_step_default_in(casadi_int i);
const char* castor_project_q_step_name_in(casadi_int i);
const char* castor_project_q_step_name_out(casadi_int i);
const casadi_int* castor_project_q_step_sparsity_in(casadi_int i);
const casadi_int* castor_project_q_step_sparsity_out(casadi_int i);
int castor_project_q_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_project_q_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_project_q_step_SZ_ARG 2
#define castor_project_q_step_SZ_RES 2
#define castor_project_q_step_SZ_IW 0
#define castor_project_q_step_SZ_W 0
int castor_project_qd(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_project_qd_checkout(void);
void castor_project_qd_release(int mem);
void castor_project_qd_incref(void);
void castor_project_qd_decref(void);
casadi_int castor_project_qd_n_in(void);
casadi_int castor_project_qd_n_out(void);
casadi_real castor_project_qd_default_in(casadi_int i);
const char* castor_project_qd_name_in(casadi_int i);
const char* castor_project_qd_name_out(casadi_int i);
const casadi_int* castor_project_qd_sparsity_in(casadi_int i);
const casadi_int* castor_project_qd_sparsity_out(casadi_int i);
int castor_project_qd_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_project_qd_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_project_qd_SZ_ARG 3
#define castor_project_qd_SZ_RES 1
#define castor_project_qd_SZ_IW 0
#define castor_project_qd_SZ_W 0
int castor_violation(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_violation_checkout(void);
void castor_violation_release(int mem);
void castor_violation_incref(void);
void castor_violation_decref(void);
casadi_int castor_violation_n_in(void);
casadi_int castor_violation_n_out(void);
casadi_real castor_violation_default_in(casadi_int i);
const char* castor_violation_name_in(casadi_int i);
const char* castor_violation_name_out(casadi_int i);
const casadi_int* castor_violation_sparsity_in(casadi_int i);
const casadi_int* castor_violation_sparsity_out(casadi_int i);
int castor_violation_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_violation_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_violation_SZ_ARG 3
#define castor_violation_SZ_RES 1
#define castor_violation_SZ_IW 0
#define castor_violation_SZ_W 0
int castor_free_project_q_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_free_project_q_step_checkout(void);
void castor_free_project_q_step_release(int mem);
void castor_free_project_q_step_incref(void);
void castor_free_project_q_step_decref(void);
casadi_int castor_free_project_q_step_n_in(void);
casadi_int castor_free_project_q_step_n_out(void);
casadi_real castor_free_project_q_step_default_in(casadi_int i);
const char* castor_free_project_q_step_name_in(casadi_int i);
const char* castor_free_project_q_step_name_out(casadi_int i);
const casadi_int* castor_free_project_q_step_sparsity_in(casadi_int i);
const casadi_int* castor_free_project_q_step_sparsity_out(casadi_int i);
int castor_free_project_q_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_free_project_q_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_free_project_q_step_SZ_ARG 2
#define castor_free_project_q_step_SZ_RES 2
#define castor_free_project_q_step_SZ_IW 0
#define castor_free_project_q_step_SZ_W 0
int castor_free_project_qd(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_free_project_qd_checkout(void);
void castor_free_project_qd_release(int mem);
void castor_free_project_qd_incref(void);
void castor_free_project_qd_decref(void);
casadi_int castor_free_project_qd_n_in(void);
casadi_int castor_free_project_qd_n_out(void);
casadi_real castor_free_project_qd_default_in(casadi_int i);
const char* castor_free_project_qd_name_in(casadi_int i);
const char* castor_free_project_qd_name_out(casadi_int i);
const casadi_int* castor_free_project_qd_sparsity_in(casadi_int i);
const casadi_int* castor_free_project_qd_sparsity_out(casadi_int i);
int castor_free_project_qd_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_free_project_qd_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_free_project_qd_SZ_ARG 3
#define castor_free_project_qd_SZ_RES 1
#define castor_free_project_qd_SZ_IW 0
#define castor_free_project_qd_SZ_W 0
int castor_free_violation(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_free_violation_checkout(void);
void castor_free_violation_release(int mem);
void castor_free_violation_incref(void);
void castor_free_violation_decref(void);
casadi_int castor_free_violation_n_in(void);
casadi_int castor_free_violation_n_out(void);
casadi_real castor_free_violation_default_in(casadi_int i);
const char* castor_free_violation_name_in(casadi_int i);
const char* castor_free_violation_name_out(casadi_int i);
const casadi_int* castor_free_violation_sparsity_in(casadi_int i);
const casadi_int* castor_free_violation_sparsity_out(casadi_int i);
int castor_free_violation_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_free_violation_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_free_violation_SZ_ARG 3
#define castor_free_violation_SZ_RES 1
#define castor_free_violation_SZ_IW 0
#define castor_free_violation_SZ_W 0
int castor_steady_residual(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_residual_checkout(void);
void castor_steady_residual_release(int mem);
void castor_steady_residual_incref(void);
void castor_steady_residual_decref(void);
casadi_int castor_steady_residual_n_in(void);
casadi_int castor_steady_residual_n_out(void);
casadi_real castor_steady_residual_default_in(casadi_int i);
const char* castor_steady_residual_name_in(casadi_int i);
const char* castor_steady_residual_name_out(casadi_int i);
const casadi_int* castor_steady_residual_sparsity_in(casadi_int i);
const casadi_int* castor_steady_residual_sparsity_out(casadi_int i);
int castor_steady_residual_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_residual_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_residual_SZ_ARG 2
#define castor_steady_residual_SZ_RES 1
#define castor_steady_residual_SZ_IW 0
#define castor_steady_residual_SZ_W 0
int castor_steady_jacobian(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_jacobian_checkout(void);
void castor_steady_jacobian_release(int mem);
void castor_steady_jacobian_incref(void);
void castor_steady_jacobian_decref(void);
casadi_int castor_steady_jacobian_n_in(void);
casadi_int castor_steady_jacobian_n_out(void);
casadi_real castor_steady_jacobian_default_in(casadi_int i);
const char* castor_steady_jacobian_name_in(casadi_int i);
const char* castor_steady_jacobian_name_out(casadi_int i);
const casadi_int* castor_steady_jacobian_sparsity_in(casadi_int i);
const casadi_int* castor_steady_jacobian_sparsity_out(casadi_int i);
int castor_steady_jacobian_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_jacobian_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_jacobian_SZ_ARG 2
#define castor_steady_jacobian_SZ_RES 1
#define castor_steady_jacobian_SZ_IW 0
#define castor_steady_jacobian_SZ_W 0
int castor_steady_outputs(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_outputs_checkout(void);
void castor_steady_outputs_release(int mem);
void castor_steady_outputs_incref(void);
void castor_steady_outputs_decref(void);
casadi_int castor_steady_outputs_n_in(void);
casadi_int castor_steady_outputs_n_out(void);
casadi_real castor_steady_outputs_default_in(casadi_int i);
const char* castor_steady_outputs_name_in(casadi_int i);
const char* castor_steady_outputs_name_out(casadi_int i);
const casadi_int* castor_steady_outputs_sparsity_in(casadi_int i);
const casadi_int* castor_steady_outputs_sparsity_out(casadi_int i);
int castor_steady_outputs_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_outputs_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_outputs_SZ_ARG 2
#define castor_steady_outputs_SZ_RES 1
#define castor_steady_outputs_SZ_IW 0
#define castor_steady_outputs_SZ_W 0
int castor_steady_solve_behind(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_solve_behind_checkout(void);
void castor_steady_solve_behind_release(int mem);
void castor_steady_solve_behind_incref(void);
void castor_steady_solve_behind_decref(void);
casadi_int castor_steady_solve_behind_n_in(void);
casadi_int castor_steady_solve_behind_n_out(void);
casadi_real castor_steady_solve_behind_default_in(casadi_int i);
const char* castor_steady_solve_behind_name_in(casadi_int i);
const char* castor_steady_solve_behind_name_out(casadi_int i);
const casadi_int* castor_steady_solve_behind_sparsity_in(casadi_int i);
const casadi_int* castor_steady_solve_behind_sparsity_out(casadi_int i);
int castor_steady_solve_behind_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_solve_behind_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_solve_behind_SZ_ARG 5
#define castor_steady_solve_behind_SZ_RES 4
#define castor_steady_solve_behind_SZ_IW 0
#define castor_steady_solve_behind_SZ_W 119
int castor_steady_solve_ahead(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_solve_ahead_checkout(void);
void castor_steady_solve_ahead_release(int mem);
void castor_steady_solve_ahead_incref(void);
void castor_steady_solve_ahead_decref(void);
casadi_int castor_steady_solve_ahead_n_in(void);
casadi_int castor_steady_solve_ahead_n_out(void);
casadi_real castor_steady_solve_ahead_default_in(casadi_int i);
const char* castor_steady_solve_ahead_name_in(casadi_int i);
const char* castor_steady_solve_ahead_name_out(casadi_int i);
const casadi_int* castor_steady_solve_ahead_sparsity_in(casadi_int i);
const casadi_int* castor_steady_solve_ahead_sparsity_out(casadi_int i);
int castor_steady_solve_ahead_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_solve_ahead_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_solve_ahead_SZ_ARG 5
#define castor_steady_solve_ahead_SZ_RES 4
#define castor_steady_solve_ahead_SZ_IW 0
#define castor_steady_solve_ahead_SZ_W 119
int castor_steady_point_behind(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_point_behind_checkout(void);
void castor_steady_point_behind_release(int mem);
void castor_steady_point_behind_incref(void);
void castor_steady_point_behind_decref(void);
casadi_int castor_steady_point_behind_n_in(void);
casadi_int castor_steady_point_behind_n_out(void);
casadi_real castor_steady_point_behind_default_in(casadi_int i);
const char* castor_steady_point_behind_name_in(casadi_int i);
const char* castor_steady_point_behind_name_out(casadi_int i);
const casadi_int* castor_steady_point_behind_sparsity_in(casadi_int i);
const casadi_int* castor_steady_point_behind_sparsity_out(casadi_int i);
int castor_steady_point_behind_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_point_behind_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_point_behind_SZ_ARG 5
#define castor_steady_point_behind_SZ_RES 4
#define castor_steady_point_behind_SZ_IW 0
#define castor_steady_point_behind_SZ_W 119
int castor_steady_point_ahead(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int castor_steady_point_ahead_checkout(void);
void castor_steady_point_ahead_release(int mem);
void castor_steady_point_ahead_incref(void);
void castor_steady_point_ahead_decref(void);
casadi_int castor_steady_point_ahead_n_in(void);
casadi_int castor_steady_point_ahead_n_out(void);
casadi_real castor_steady_point_ahead_default_in(casadi_int i);
const char* castor_steady_point_ahead_name_in(casadi_int i);
const char* castor_steady_point_ahead_name_out(casadi_int i);
const casadi_int* castor_steady_point_ahead_sparsity_in(casadi_int i);
const casadi_int* castor_steady_point_ahead_sparsity_out(casadi_int i);
int castor_steady_point_ahead_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int castor_steady_point_ahead_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define castor_steady_point_ahead_SZ_ARG 5
#define castor_steady_point_ahead_SZ_RES 4
#define castor_steady_point_ahead_SZ_IW 0
#define castor_steady_point_ahead_SZ_W 119
void castor_model_casadi_version(int* major, int* minor, int* patch);
int castor_model_casadi_int_size(void);
int castor_model_casadi_real_size(void);
#ifdef __cplusplus
} /* extern "C" */
#endif

/* --- Embedding API (codegen/templates/castor_api.h.in): identity, parameters by name, solvers that
 * return a status. Plain C99, no dynamic memory, no mutable static data: reentrant and thread-safe. */
#ifdef __cplusplus
extern "C" {
#endif

/* Identity. CASTOR_MODEL_TEXT_SHA256 is the SHA-256 of the generated text (castor_model.c and
 * castor_model.h, each without its first line, with this hash written as 64 zeros): it changes with
 * the model AND with the CasADi version that wrote the C. castor_model_id() returns the string the
 * library was compiled with: compare it with CASTOR_MODEL_ID to detect a library that does not
 * belong to this header (strcmp(castor_model_id(), CASTOR_MODEL_ID) != 0). */
#define CASTOR_MODEL_TEXT_SHA256 "0dd0ed1b2b3d9f558beacc36fcbbd2bb6fa4a09c16dba95ea9112136eafa217f"
#define CASTOR_MODEL_SHA256 CASTOR_MODEL_TEXT_SHA256 /* older name of the same hash */
#define CASTOR_MODEL_ID CASTOR_MODEL_TEXT_SHA256
#define CASTOR_CASADI_VERSION "3.8.2"
#define CASTOR_MODEL_VERSION "0.1.0" /* version of castor_casadi that generated this model */
const char* castor_model_id(void);

/* Parameter vectors of the built-in designs (castor_casadi.parameters.Parameters), for
 *   casadi_real p[CASTOR_N_P] = CASTOR_P_DEFAULT_HARD;
 * then castor_p_set(p, "phi_x", 0.1). They hold the default r_turn = 1000 m as kappa = 1/r_turn =
 * 0.001 1/m: set "kappa" for your turn (0 for a straight line). */
/* Table II chair on the hard floor (Table I) */
#define CASTOR_P_DEFAULT_HARD { \
    0.095, /* r_w [m] */ \
    0.0, /* r_c [m] */ \
    0.28, /* r_r [m] */ \
    0.05, /* L_ex [m] */ \
    0.0, /* L_ey [m] */ \
    0.175, /* L_df [m] */ \
    0.0, /* sigma [rad] */ \
    0.0, /* phi_x [rad] */ \
    0.0, /* phi_y [rad] */ \
    0.44, /* a_f1 [m] */ \
    0.0, /* b_f1 [m] */ \
    0.28, /* b_r1 [m] */ \
    -0.1, /* a_P [m] */ \
    101.9367991845056, /* m_wc [kg] */ \
    6.0, /* I_B3_G [kg m^2] */ \
    0.0, /* m_w [kg] */ \
    0.0, /* m_f [kg] */ \
    0.0, /* I_w_s [kg m^2] */ \
    0.0, /* I_w_d [kg m^2] */ \
    0.0, /* I_f1 [kg m^2] */ \
    0.0, /* I_f2 [kg m^2] */ \
    0.0, /* I_f3 [kg m^2] */ \
    0.02, /* f_rf [-] */ \
    0.005, /* f_rr [-] */ \
    9.81, /* g [m/s^2] */ \
    0.8, /* mu [-] */ \
    0.8, /* v_wc [m/s] */ \
    0.001, /* kappa [1/m] */ \
    0.3333333333333333, /* P_f [-] */ \
    0.283, /* b_P [m] */ \
    0.0, /* F_P [N] */ \
    0.0 /* M_P [N m] */ \
  }
/* Table II chair on the carpet floor (Table I) */
#define CASTOR_P_DEFAULT_CARPET { \
    0.095, /* r_w [m] */ \
    0.0, /* r_c [m] */ \
    0.28, /* r_r [m] */ \
    0.05, /* L_ex [m] */ \
    0.0, /* L_ey [m] */ \
    0.175, /* L_df [m] */ \
    0.0, /* sigma [rad] */ \
    0.0, /* phi_x [rad] */ \
    0.0, /* phi_y [rad] */ \
    0.44, /* a_f1 [m] */ \
    0.0, /* b_f1 [m] */ \
    0.28, /* b_r1 [m] */ \
    -0.1, /* a_P [m] */ \
    101.9367991845056, /* m_wc [kg] */ \
    6.0, /* I_B3_G [kg m^2] */ \
    0.0, /* m_w [kg] */ \
    0.0, /* m_f [kg] */ \
    0.0, /* I_w_s [kg m^2] */ \
    0.0, /* I_w_d [kg m^2] */ \
    0.0, /* I_f1 [kg m^2] */ \
    0.0, /* I_f2 [kg m^2] */ \
    0.0, /* I_f3 [kg m^2] */ \
    0.035, /* f_rf [-] */ \
    0.015, /* f_rr [-] */ \
    9.81, /* g [m/s^2] */ \
    0.8, /* mu [-] */ \
    0.8, /* v_wc [m/s] */ \
    0.001, /* kappa [1/m] */ \
    0.3333333333333333, /* P_f [-] */ \
    0.283, /* b_P [m] */ \
    0.0, /* F_P [N] */ \
    0.0 /* M_P [N m] */ \
  }
/* Table II chair on the hard floor (Table I), phi_x = 0.05, phi_y = 0.1 */
#define CASTOR_P_THESIS_DESIGN_HARD { \
    0.095, /* r_w [m] */ \
    0.0, /* r_c [m] */ \
    0.28, /* r_r [m] */ \
    0.05, /* L_ex [m] */ \
    0.0, /* L_ey [m] */ \
    0.175, /* L_df [m] */ \
    0.0, /* sigma [rad] */ \
    0.05, /* phi_x [rad] */ \
    0.1, /* phi_y [rad] */ \
    0.44, /* a_f1 [m] */ \
    0.0, /* b_f1 [m] */ \
    0.28, /* b_r1 [m] */ \
    -0.1, /* a_P [m] */ \
    101.9367991845056, /* m_wc [kg] */ \
    6.0, /* I_B3_G [kg m^2] */ \
    0.0, /* m_w [kg] */ \
    0.0, /* m_f [kg] */ \
    0.0, /* I_w_s [kg m^2] */ \
    0.0, /* I_w_d [kg m^2] */ \
    0.0, /* I_f1 [kg m^2] */ \
    0.0, /* I_f2 [kg m^2] */ \
    0.0, /* I_f3 [kg m^2] */ \
    0.02, /* f_rf [-] */ \
    0.005, /* f_rr [-] */ \
    9.81, /* g [m/s^2] */ \
    0.8, /* mu [-] */ \
    0.8, /* v_wc [m/s] */ \
    0.001, /* kappa [1/m] */ \
    0.3333333333333333, /* P_f [-] */ \
    0.283, /* b_P [m] */ \
    0.0, /* F_P [N] */ \
    0.0 /* M_P [N m] */ \
  }
/* Table II chair on the carpet floor (Table I), phi_x = 0.05, phi_y = 0.1 */
#define CASTOR_P_THESIS_DESIGN_CARPET { \
    0.095, /* r_w [m] */ \
    0.0, /* r_c [m] */ \
    0.28, /* r_r [m] */ \
    0.05, /* L_ex [m] */ \
    0.0, /* L_ey [m] */ \
    0.175, /* L_df [m] */ \
    0.0, /* sigma [rad] */ \
    0.05, /* phi_x [rad] */ \
    0.1, /* phi_y [rad] */ \
    0.44, /* a_f1 [m] */ \
    0.0, /* b_f1 [m] */ \
    0.28, /* b_r1 [m] */ \
    -0.1, /* a_P [m] */ \
    101.9367991845056, /* m_wc [kg] */ \
    6.0, /* I_B3_G [kg m^2] */ \
    0.0, /* m_w [kg] */ \
    0.0, /* m_f [kg] */ \
    0.0, /* I_w_s [kg m^2] */ \
    0.0, /* I_w_d [kg m^2] */ \
    0.0, /* I_f1 [kg m^2] */ \
    0.0, /* I_f2 [kg m^2] */ \
    0.0, /* I_f3 [kg m^2] */ \
    0.035, /* f_rf [-] */ \
    0.015, /* f_rr [-] */ \
    9.81, /* g [m/s^2] */ \
    0.8, /* mu [-] */ \
    0.8, /* v_wc [m/s] */ \
    0.001, /* kappa [1/m] */ \
    0.3333333333333333, /* P_f [-] */ \
    0.283, /* b_P [m] */ \
    0.0, /* F_P [N] */ \
    0.0 /* M_P [N m] */ \
  }
/* Index of the parameter called name (a P_NAMES entry, e.g. "phi_x"), or -1 if there is none. */
int castor_p_index(const char* name);
/* Name, SI unit and one-line description of parameter i, or 0 (a null pointer) if i is not in
 * [0, CASTOR_N_P). */
const char* castor_p_name(int i);
const char* castor_p_unit(int i);
const char* castor_p_description(int i);
/* p[castor_p_index(name)] = value; returns that index, or -1 (p unchanged) if the name is unknown. */
int castor_p_set(casadi_real* p, const char* name, casadi_real value);
/* Index of the first parameter that is not finite or lies outside its allowed range (the ranges of
 * castor_casadi.parameters, e.g. r_w > 0, |phi_x| < pi/2, 0 <= P_f <= 1), or -1 if p is valid
 * (p: CASTOR_N_P values, not a null pointer). */
int castor_p_check(const casadi_real* p);

/* Status of every solver entry point below (the raw CasADi functions above return 0 even when their
 * Newton iteration fails; use these). A non-OK status always means the result must not be used:
 *   CASTOR_OK               converged (residual <= tolerance) and every output is finite;
 *   CASTOR_NOT_CONVERGED    the residual (written to *residual) is above the tolerance or is NaN
 *                           (NaN: the iteration diverged to non-finite values);
 *   CASTOR_NONFINITE_INPUT  an input (p, q, qd) holds NaN or +-inf; nothing was computed;
 *   CASTOR_NONFINITE_OUTPUT converged, but an output is NaN or +-inf (degenerate geometry);
 *   CASTOR_INVALID_INPUT    an input is finite but not allowed: castor_p_check(p) >= 0 names the
 *                           parameter (e.g. r_w = 0), or v_wc = 0 / an unknown start for castor_steady,
 *                           or a null pointer where an array is required; nothing was computed. */
typedef enum castor_status {
  CASTOR_OK = 0,
  CASTOR_NOT_CONVERGED = 1,
  CASTOR_NONFINITE_INPUT = 2,
  CASTOR_NONFINITE_OUTPUT = 3,
  CASTOR_INVALID_INPUT = 4
} castor_status;
/* "CASTOR_OK", "CASTOR_NOT_CONVERGED", ...; "unknown status" for any other value. */
const char* castor_status_name(int status);

/* Exact steady state (uniform circular motion), as castor_casadi.steady_state: Newton from the
 * wheel-behind-the-stem (CASTOR_START_BEHIND) or wheel-ahead (CASTOR_START_AHEAD) start.
 * p[CASTOR_N_P] in; w[CASTOR_N_W] (root, CASTOR_W_*), out[CASTOR_N_OUT] (outputs, CASTOR_OUT_*) and
 * *residual (max-norm of the scaled residual, NaN kept) out; any of w, out, residual may be 0.
 * Converged means residual <= CASTOR_STEADY_TOL. On NONFINITE_INPUT and INVALID_INPUT w and out are
 * filled with NaN; on NOT_CONVERGED and NONFINITE_OUTPUT they hold the last iterate. Which root is the
 * stable one: out[CASTOR_OUT_STABILITY] < 0 (out[CASTOR_OUT_TRAILING] > 0: the castor trails). */
#define CASTOR_START_BEHIND 0
#define CASTOR_START_AHEAD 1
#define CASTOR_STEADY_TOL 1e-10
castor_status castor_steady(const casadi_real* p, int start, casadi_real* w, casadi_real* out,
                            casadi_real* residual);

/* Projection of a state onto the constraints, as castor_casadi.simulation.Simulator.project (Appendix
 * F.E), with the same generated Functions (castor_project_q_step, castor_project_qd, castor_violation;
 * castor_free_*): Gauss-Newton on the holonomic contact constraint (A.157) until |C_normal| <=
 * CASTOR_PROJECT_TOL (at most CASTOR_PROJECT_MAX_ITER evaluations of the step, as Simulator.project's
 * max_iter), then the minimum-norm velocity correction (A.160), applied twice as in Python.
 * q[CASTOR_N_Q], qd[CASTOR_N_Q] are changed in place. *residual (may be 0) is the constraint violation
 * afterwards, max(|C_normal|, |C_q,normal qd|, max |C_nonholonomic|) as Simulator.violation, NaN kept;
 * OK means |C_normal| <= CASTOR_PROJECT_TOL and residual <= CASTOR_PROJECT_TOL * max(1, max |qd|).
 * castor_project uses the CASTOR_N_LAMBDA constraints of the uniform-motion mode (castor_rhs),
 * castor_free_project the first CASTOR_FREE_N_LAMBDA of them (the free-input mode, castor_free_rhs).
 * On NONFINITE_INPUT and INVALID_INPUT q and qd are unchanged. */
#define CASTOR_PROJECT_TOL 1e-13
#define CASTOR_PROJECT_MAX_ITER 50
castor_status castor_project(casadi_real* q, casadi_real* qd, const casadi_real* p, casadi_real* residual);
castor_status castor_free_project(casadi_real* q, casadi_real* qd, const casadi_real* p,
                                  casadi_real* residual);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CASTOR_MODEL_H */
