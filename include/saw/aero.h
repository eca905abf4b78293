/*
 * saw/aero.h -- the nonlinear static aeroelastic solver of the swept semi-wing (paper eqs.
 * (2)-(3), docs/aeroelastic.md §1): beam stiffness + panel-method section loads by simple sweep
 * theory, Newton with the analytic tangent (or the paper's fixed-point iteration), and
 * sensitivities from the converged tangent.
 *
 * Life cycle (SUNDIALS style):
 *   saw_aero_model_create(&model, &wing, &err);          shared, read-only afterwards
 *   saw_aero_model_prepare(model, n, tef_deg, lef_deg);  factor flapped sections up front
 *   saw_aero_solver_create(&ws, model, &err);            one workspace per thread
 *   saw_aero_solve(ws, &point, d0, &result, &err);       many times; allocates nothing for
 *                                                        prepared (tef, lef) pairs
 *   saw_aero_solver_free(ws); saw_aero_model_free(model);
 *
 * Semi-wing = the right wing. Outputs (docs/theory.md, Conventions): lift_N is the semi-wing's
 * total upward aerodynamic force; M_Nm its moment about the body x axis through the root, positive
 * for upward lift: M = sum (lift_i y_i + t_i sin L) l_e, the vertical force's arm plus the body-x
 * component of the section torque t_i about the swept EA (docs/ aeroelastic.md §1.4); pitch_Nm the
 * moment about the body y axis through the root EA point, + nose up.
 */
#ifndef SAW_AERO_H
#define SAW_AERO_H

#include "saw/config.h"
#include "saw/error.h"

typedef struct saw_aero_model saw_aero_model;   /* wing, beam, sections: shared read-only */
typedef struct saw_aero_solver saw_aero_solver; /* per-thread workspace */

enum {
    SAW_AERO_CONVERGED = 0,
    SAW_AERO_NOT_CONVERGED = 1, /* hit max_iter */
    SAW_AERO_DIVERGED = 2,      /* tangent not positive definite: past static divergence */
    SAW_AERO_STALLED = 3        /* some section's |Cl| > cl_max */
};
const char *saw_aero_status_name(int status); /* "converged", "not converged", ... */

typedef struct saw_aero_point {
    double tef_deg;   /* [deg] TE surface deflection, > 0 trailing edge down */
    double lef_deg;   /* [deg] LE surface deflection, > 0 leading edge down */
    double alpha_deg; /* [deg] rigid (root) streamwise angle of attack */
    double speed_m_s; /* [m/s] airspeed V */
    double p_rad_s;   /* [rad/s] roll rate (+ right wing down): adds +p y / V on this wing */
    double wg_m_s;    /* [m/s] vertical gust (+ up, i.e. increases alpha): adds wg / V */
} saw_aero_point;

typedef struct saw_aero_result {
    int status;           /* SAW_AERO_* */
    int iterations;       /* Newton / fixed-point iterations done */
    double residual;      /* [-] final relative residual |K d - F| / |F| */
    double lift_N;        /* [N] semi-wing lift */
    double M_Nm;          /* [N m] semi-wing rolling moment about body x at the root */
    double pitch_Nm;      /* [N m] semi-wing pitching moment, + nose up */
    double tip_w_m;       /* [m] tip deflection, + up */
    double tip_twist_deg; /* [deg] tip streamwise twist theta cos(L) - w' sin(L) */
    /* sensitivities (per radian of the input) from the converged tangent */
    double dlift_dtef, dM_dtef;     /* [N/rad], [N m/rad] */
    double dlift_dlef, dM_dlef;     /* [N/rad], [N m/rad] */
    double dlift_dp, dM_dp;         /* [N s/rad], [N m s/rad] */
    double dlift_dalpha, dM_dalpha; /* [N/rad], [N m/rad] */
} saw_aero_result;

/* Per-station detail for `saw-gen solve --stations`. */
typedef struct saw_aero_station {
    double s_m;         /* [m] station (beam mid-point) along the EA */
    double y_m;         /* [m] spanwise position */
    double w_m;         /* [m] deflection at the station, exact (see theta_deg) */
    double theta_deg;   /* [deg] twist about the EA at the station, exact for the beam's
                           uniform loads: the element's interpolated twist theta_e (the one
                           alpha_n uses) plus its own torque's t l^2/(8 GJ); likewise w_m holds
                           N l^4/(384 (EI - K^2/GJ)) (docs/aeroelastic.md §2) */
    double alpha_n_deg; /* [deg] normal angle of attack, from theta_e */
    double cl;          /* [-] section lift coefficient (normal) */
    double lift_N_m;    /* [N/m] lift per unit EA length */
    double torque_Nm_m; /* [N m/m] aerodynamic torque about the EA per unit length, + nose up */
    double alpha_i_deg; /* [deg] streamwise induced angle from the lattice (0 in strip theory) */
} saw_aero_station;

/* The wing's beam, airfoil and clean sections (the wing must outlive the model). Returns
 * SAW_OK; SAW_E_INVAL a wing the solver cannot model (no wing, n_sections out of range,
 * unequal beams, and saw_beam_create_from_wing's refusals); SAW_E_SINGULAR a beam or section
 * matrix that cannot be factored; SAW_E_NOMEM. *out is NULL on failure. */
int saw_aero_model_create(saw_aero_model **out, const saw_wing *wing, saw_error *err);
void saw_aero_model_free(saw_aero_model *m); /* NULL-safe */
int saw_aero_model_ndof(const saw_aero_model *m);
/* Factor the sections needed for these (tef, lef) pairs (and their sensitivity partners)
 * so that solvers share them read-only. Call outside parallel regions. Returns SAW_OK;
 * SAW_E_INVAL no model, NULL arrays or n < 0; SAW_E_DOMAIN a pair not finite; SAW_E_NOMEM; a
 * section's SAW_E_SINGULAR / SAW_E_DOMAIN (the message names the pair). */
int saw_aero_model_prepare(saw_aero_model *m, int n, const double *tef_deg, const double *lef_deg,
                           saw_error *err);

/* Returns SAW_OK; SAW_E_INVAL no model; SAW_E_NOMEM. */
int saw_aero_solver_create(saw_aero_solver **out, const saw_aero_model *m, saw_error *err);
void saw_aero_solver_free(saw_aero_solver *s); /* NULL-safe */

/* Solve one point. d0 (length ndof, may be NULL) is a warm start. When d0 is bitwise one
 * of the solver's last two converged solutions (Newton) at the same tef, lef, alpha, p and
 * wg, the solve starts from its extrapolation to this speed along the solution's tangent
 * dd/dV (and, when that solution was itself reached this way, along the quadratic through
 * the previous one): walking a speed line, most points then converge in one Newton step.
 * With the vortex lattice d0 holds the beam dofs and the circulations, both extrapolated
 * (the tangent includes the speed dependence of the symmetric base state, which is still
 * solved from rest and is never one of those solutions). The start depends only on d0 and
 * on that stored solution, so a speed line walked in order gives the same bits whether or
 * not one other solve comes between two of its points (the table sweep and its direct
 * check), and whatever base states the solver had cached. Non-convergence,
 * divergence and stall are reported in res->status with SAW_OK returned; a negative
 * return is a real error: SAW_E_INVAL no solver, point or result; SAW_E_DOMAIN a point
 * value not finite, V <= 0, tef / lef outside the config's limits or |alpha| > 45 deg;
 * SAW_E_NOMEM / SAW_E_SINGULAR factoring the sections of a pair the model did not
 * prepare. */
int saw_aero_solve(saw_aero_solver *s, const saw_aero_point *pt, const double *d0,
                   saw_aero_result *res, saw_error *err);
/* The last solve's displacement vector (ndof) and stations (n_sections entries);
 * stations returns SAW_OK, or SAW_E_INVAL (err not set) before the first solve. */
const double *saw_aero_solver_state(const saw_aero_solver *s);
int saw_aero_solver_stations(const saw_aero_solver *s, saw_aero_station *st);

/* The wing (the model's copy) a solver works on. */
const saw_wing *saw_aero_solver_wing(const saw_aero_solver *s);
/* Sign of det of the tangent K - dF/dd of the linearized problem (d = 0, clean sections) at
 * a rigid alpha and speed V, into *sign: > 0 below static divergence, <= 0 past it (0:
 * singular). Overwrites the solver's state. SAW_OK, or the section cache's error. */
int saw_aero_solver_linear_det_sign(saw_aero_solver *s, double alpha_deg, double V, int *sign,
                                    saw_error *err);

/* Relative residual after each evaluation of the last solve (count returned; *rel points
 * into the workspace, valid until the next solve). Used to assert Newton's order. */
int saw_aero_solver_history(const saw_aero_solver *s, const double **rel);

/* Cost split of solves, accumulated while enabled (for tests/bench_aero.c). */
typedef struct saw_aero_timing {
    double section_s;  /* [s] saw_section_eval calls inside load evaluations */
    double assembly_s; /* [s] rest of the load/tangent evaluations */
    double factor_s;   /* [s] LU factorizations and solves (Cholesky solves for fixed point) */
    long n_eval;       /* load evaluations */
    long n_factor;     /* LU factorizations */
} saw_aero_timing;
void saw_aero_solver_set_timing(saw_aero_solver *s, int on); /* resets the counters */
void saw_aero_solver_get_timing(const saw_aero_solver *s, saw_aero_timing *t);

/* Characteristic speeds at a rigid alpha (docs/aeroelastic.md §1). A speed that does not exist
 * below wing->v_max_m_s is reported as NaN. Each to 0.01 m/s. */
typedef struct saw_aero_speeds {
    double divergence_m_s;  /* tangent singular */
    double te_reversal_m_s; /* dM/d(tef) = 0 under antisymmetric deflection */
    double le_reversal_m_s; /* dM/d(lef) = 0 */
    double critical_m_s;    /* semi-wing lift independent of tef (paper Fig. 3) */
} saw_aero_speeds;
/* Returns SAW_OK; SAW_E_INVAL no solver or output; SAW_E_DOMAIN alpha not finite or
 * |alpha| > 45 deg, or v_max_m_s too low to search; SAW_E_NOCONV no converged solution at
 * the lowest speed; or saw_aero_solve's codes. */
int saw_aero_speeds_find(saw_aero_solver *s, double alpha_deg, saw_aero_speeds *out,
                         saw_error *err);

#endif
