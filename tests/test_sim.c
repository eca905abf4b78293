/*
 * test_sim.c -- the closed-loop roll simulation (runtime/sim.c).
 *
 * Analytic cases first: with linear aerodynamics (eq. (7)), ideal actuators and a P or PI
 * law, the closed loop has the transfer function that follows from eq. (8):
 *   p(s) = L_d / (s - L_p) d(s),  L_d d = v = (Kp + Ki/s)(r - p)
 *   => p/r = (Kp s + Ki) / (s^2 + (Kp - L_p) s + Ki)      (PI)
 *      p/r = Kp / (s + Kp - L_p)                          (P)
 * and phi = p / s (eq. (9)). The step response is evaluated by partial fractions and
 * compared to the RK4 run; then the RK4 order is measured. Then the physics of the wing
 * sign conventions, actuators, saturation and anti-windup, and bad input.
 */
#include <complex.h>
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "saw/scenario.h"
#include "saw/sim.h"

#define DEG (M_PI / 180.0)

static const double LP = -4.0, LTE = 60.0, LLE = 20.0; /* eq. (7) constants */

static char *lin_text(const char *strategy, double dt, double kp, double ki, double dur,
                      const char *extra)
{
    static char buf[4096];
    snprintf(buf, sizeof buf,
             "[sim]\ndt_s = %.17g\nduration_s = %.17g\nstrategy = %s\naero = linear\n"
             "[aircraft]\nIxx_kgm2 = 2.5\nrho_kg_m3 = 1.225\nmass_kg = 10\n"
             "[speed]\ninitial_m_s = 40\n"
             "[reference.1]\nkind = step\nt_s = 0\nvalue_deg_s = 2\n"
             "[controller]\nkp_per_s = %.17g\nki_per_s2 = %.17g\nkd = 0\nantiwindup = none\n"
             "schedule_k = 0\n"
             "[actuator]\ntau_s = 0\nrate_deg_s = inf\nte_min_deg = -45\nte_max_deg = 45\n"
             "le_min_deg = -45\nle_max_deg = 45\n"
             "[linear]\nL_p_per_s = %.17g\nL_dte_per_s2 = %.17g\nL_dle_per_s2 = %.17g\n%s",
             dt, dur, strategy, kp, ki, LP, LTE, LLE, extra ? extra : "");
    return buf;
}

/* Analytic closed-loop step response (size r0) of p and phi at t. */
static void analytic(double kp, double ki, double r0, double t, double *p, double *phi)
{
    if (ki == 0) {
        double a = kp - LP;
        *p = kp * r0 / a * (1 - exp(-a * t));
        *phi = kp * r0 / a * (t - (1 - exp(-a * t)) / a);
        return;
    }
    /* roots of s^2 + (kp - Lp) s + ki, residues of r0 (kp s + ki) / (s (s - s1)(s - s2)) */
    double a = kp - LP, b = ki;
    double complex disc = csqrt(a * a - 4 * b);
    double complex s1 = (-a + disc) / 2, s2 = (-a - disc) / 2;
    double complex c1 = r0 * (kp * s1 + ki) / (s1 * (s1 - s2));
    double complex c2 = r0 * (kp * s2 + ki) / (s2 * (s2 - s1));
    /* residue at 0 is r0 ki / (s1 s2) = r0 */
    *p = creal(r0 + c1 * cexp(s1 * t) + c2 * cexp(s2 * t));
    *phi = creal(r0 * t + c1 * (cexp(s1 * t) - 1) / s1 + c2 * (cexp(s2 * t) - 1) / s2);
}

/* RK4 error bound of the closed loop: r0 (lambda_max dt)^4, lambda_max the fastest pole
 * (the global error of RK4 on y' = lambda y over t = O(1/lambda) is ~ (lambda dt)^4 / 120). */
static double rk4_tol(double kp, double ki, double r0, double dt)
{
    double a = kp - LP;
    double lam = ki == 0 ? a : cabs((-a - csqrt(a * a - 4 * ki)) / 2);
    return r0 * pow(lam * dt, 4);
}

typedef struct run_out {
    double max_err_p, max_err_phi; /* [rad/s], [rad] vs analytic */
    saw_sim_metrics m;
} run_out;

static run_out run_linear(const char *strategy, double dt, double kp, double ki, double dur)
{
    saw_scenario sc;
    saw_error err = {0};
    int rc = saw_scenario_parse(&sc, lin_text(strategy, dt, kp, ki, dur, NULL), "lin.ini", &err);
    cr_assert_eq(rc, SAW_OK, "%s", err.msg);
    saw_sim_options o;
    saw_sim_options_default(&o);
    saw_sim *sim;
    rc = saw_sim_create(&sim, &sc, &o, &err);
    cr_assert_eq(rc, SAW_OK, "%s", err.msg);
    size_t nr = saw_sim_trace_rows(&sc);
    saw_sim_trace tr = {calloc(nr * SAW_SIM_NCOL, sizeof(double)), nr, 0, 0};
    run_out r = {0};
    rc = saw_sim_run(sim, 1, 0, NULL, &tr, &r.m, &err);
    cr_assert_eq(rc, SAW_OK, "%s", err.msg);
    cr_assert_eq(tr.n_rows, nr);
    for (size_t i = 0; i < tr.n_rows; i++) {
        const double *row = tr.rows + i * SAW_SIM_NCOL;
        double pa, phia;
        analytic(kp, ki, 2 * DEG, row[SAW_SIM_C_T], &pa, &phia);
        r.max_err_p = fmax(r.max_err_p, fabs(row[SAW_SIM_C_P] * DEG - pa));
        r.max_err_phi = fmax(r.max_err_phi, fabs(row[SAW_SIM_C_PHI] * DEG - phia));
    }
    free(tr.rows);
    saw_sim_free(sim);
    saw_scenario_free(&sc);
    return r;
}

Test(sim, closed_loop_P_equals_eq8_first_order_lag)
{
    run_out r = run_linear("te", 1e-3, 8.0, 0.0, 2.0);
    cr_log_info("P: max |p - analytic| = %.3g rad/s, phi %.3g rad\n", r.max_err_p, r.max_err_phi);
    double tol = rk4_tol(8.0, 0.0, 2 * DEG, 1e-3);
    cr_log_info("P: RK4 tolerance %.3g\n", tol);
    cr_expect_lt(r.max_err_p, tol);
    cr_expect_lt(r.max_err_phi, tol);
}

Test(sim, closed_loop_PI_equals_eq8_second_order_for_every_strategy)
{
    /* underdamped (a^2 < 4 ki) and overdamped gains; te, le and allocate all invert the
     * same constant effectiveness, so all give the same loop */
    const char *strat[] = {"te", "le", "te-reversal", "allocate"};
    const double gains[][2] = {{6.0, 40.0}, {20.0, 30.0}};
    for (int g = 0; g < 2; g++)
        for (int k = 0; k < 4; k++) {
            run_out r = run_linear(strat[k], 1e-3, gains[g][0], gains[g][1], 3.0);
            cr_log_info("PI %s kp %g ki %g: max |p err| %.3g rad/s, |phi err| %.3g rad\n",
                        strat[k], gains[g][0], gains[g][1], r.max_err_p, r.max_err_phi);
            double tol = rk4_tol(gains[g][0], gains[g][1], 2 * DEG, 1e-3);
            cr_expect_lt(r.max_err_p, tol, "%s: %g > %g", strat[k], r.max_err_p, tol);
            cr_expect_lt(r.max_err_phi, tol, "%s", strat[k]);
        }
}

Test(sim, rk4_is_fourth_order_on_the_PI_loop)
{
    /* stiff enough gains that the error is well above round-off at these steps */
    double e[3], dts[3] = {0.01, 0.005, 0.0025};
    for (int i = 0; i < 3; i++)
        e[i] = run_linear("te", dts[i], 30.0, 200.0, 2.0).max_err_p;
    double o1 = log2(e[0] / e[1]), o2 = log2(e[1] / e[2]);
    cr_log_info("RK4 errors %.3e %.3e %.3e, orders %.3f %.3f\n", e[0], e[1], e[2], o1, o2);
    cr_expect(o1 > 3.7 && o1 < 4.3, "order %g", o1);
    cr_expect(o2 > 3.8 && o2 < 4.2, "order %g", o2);
}

/* ---- physics and conventions with the linear provider ---- */

static saw_sim *make(saw_scenario *sc, const char *text, saw_error *err)
{
    int rc = saw_scenario_parse(sc, text, "t.ini", err);
    cr_assert_eq(rc, SAW_OK, "%s", err->msg);
    saw_sim_options o;
    saw_sim_options_default(&o);
    saw_sim *sim = NULL;
    rc = saw_sim_create(&sim, sc, &o, err);
    cr_assert_eq(rc, SAW_OK, "%s", err->msg);
    return sim;
}

Test(sim, positive_command_rolls_right_and_left_surface_goes_down)
{
    saw_scenario sc;
    saw_error err = {0};
    saw_sim *sim = make(&sc, lin_text("te", 1e-3, 8, 0, 1.0, NULL), &err);
    size_t nr = saw_sim_trace_rows(&sc);
    saw_sim_trace tr = {calloc(nr * SAW_SIM_NCOL, sizeof(double)), nr, 0, 0};
    saw_sim_metrics m;
    cr_assert_eq(saw_sim_run(sim, 1, 0, NULL, &tr, &m, &err), SAW_OK, "%s", err.msg);
    const double *row = tr.rows + (nr / 2) * SAW_SIM_NCOL;
    cr_expect_gt(row[SAW_SIM_C_P], 0);
    cr_expect_gt(row[SAW_SIM_C_TEF_L], 0, "left TE down for a right roll");
    cr_expect_lt(row[SAW_SIM_C_TEF_R], 0);
    cr_expect_float_eq(row[SAW_SIM_C_TEF_L], -row[SAW_SIM_C_TEF_R], 1e-12);
    cr_expect_gt(row[SAW_SIM_C_LROLL], 0, "L = M_left - M_right > 0");
    free(tr.rows);
    saw_sim_free(sim);
    saw_scenario_free(&sc);
}

Test(sim, actuator_lag_and_rate_limit)
{
    /* open loop in effect: huge error at t=0 saturates; with a 10 deg/s rate limit the
     * surface needs 1 s to reach 10 deg */
    saw_scenario sc;
    saw_error err = {0};
    static char txt[4096];
    snprintf(txt, sizeof txt,
             "[sim]\ndt_s = 0.001\nduration_s = 1.5\nstrategy = te\naero = linear\n"
             "[aircraft]\nIxx_kgm2 = 2.5\nrho_kg_m3 = 1.225\n[speed]\ninitial_m_s = 40\n"
             "[reference.1]\nkind = step\nt_s = 0\nvalue_deg_s = 500\n"
             "[controller]\nkp_per_s = 1000\nki_per_s2 = 0\nschedule_k = 0\n"
             "[actuator]\ntau_s = 0.001\nrate_deg_s = 10\n"
             "[linear]\nL_p_per_s = -4\nL_dte_per_s2 = 60\n");
    saw_sim *sim = make(&sc, txt, &err);
    size_t nr = saw_sim_trace_rows(&sc);
    saw_sim_trace tr = {calloc(nr * SAW_SIM_NCOL, sizeof(double)), nr, 0, 0};
    saw_sim_metrics m;
    cr_assert_eq(saw_sim_run(sim, 1, 0, NULL, &tr, &m, &err), SAW_OK, "%s", err.msg);
    double d05 = tr.rows[500 * SAW_SIM_NCOL + SAW_SIM_C_TEF_L];
    double d12 = tr.rows[1200 * SAW_SIM_NCOL + SAW_SIM_C_TEF_L];
    cr_expect_float_eq(d05, 5.0, 1e-6, "rate limited: 10 deg/s x 0.5 s, got %g", d05);
    cr_expect_float_eq(d12, 10.0, 1e-9, "position limit, got %g", d12);
    cr_expect_float_eq(tr.rows[500 * SAW_SIM_NCOL + SAW_SIM_C_CMD_TEF_L], 10.0, 1e-12);
    cr_expect_gt(m.saturated_s, 1.4);
    cr_expect_float_eq(m.max_tef_deg, 10.0, 1e-9);
    free(tr.rows);
    saw_sim_free(sim);
    saw_scenario_free(&sc);
}

Test(sim, backcalc_antiwindup_limits_overshoot_after_saturation)
{
    /* a step that saturates for a while: without anti-windup the integral winds up and the
     * overshoot is larger than with back-calculation */
    double over[2];
    const char *aw[2] = {"none", "backcalc"};
    for (int k = 0; k < 2; k++) {
        static char txt[4096];
        snprintf(txt, sizeof txt,
                 "[sim]\ndt_s = 0.001\nduration_s = 4\nstrategy = te\naero = linear\n"
                 "[aircraft]\nIxx_kgm2 = 2.5\nrho_kg_m3 = 1.225\n[speed]\ninitial_m_s = 40\n"
                 "[reference.1]\nkind = step\nt_s = 0\nvalue_deg_s = 20\n"
                 "[controller]\nkp_per_s = 10\nki_per_s2 = 100\nschedule_k = 0\n"
                 "antiwindup = %s\ntt_s = 0.05\n"
                 "[actuator]\ntau_s = 0\nte_min_deg = -1.5\nte_max_deg = 1.5\n"
                 "[linear]\nL_p_per_s = -4\nL_dte_per_s2 = 60\n", aw[k]);
        saw_scenario sc;
        saw_error err = {0};
        saw_sim *sim = make(&sc, txt, &err);
        saw_sim_metrics m;
        cr_assert_eq(saw_sim_run(sim, 1, 0, NULL, NULL, &m, &err), SAW_OK, "%s", err.msg);
        over[k] = m.max_p_deg_s - 20;
        cr_expect_gt(m.saturated_s, 0.05);
        saw_sim_free(sim);
        saw_scenario_free(&sc);
    }
    cr_log_info("overshoot: none %.3f deg/s, backcalc %.3f deg/s\n", over[0], over[1]);
    cr_expect_gt(over[0], 1.0, "wind-up must show without anti-windup");
    cr_expect_lt(over[1], 0.5 * over[0]);
}

Test(sim, settling_windows_of_a_square_reference)
{
    static char txt[4096];
    snprintf(txt, sizeof txt,
             "[sim]\ndt_s = 0.001\nduration_s = 20\nstrategy = te\naero = linear\n"
             "[aircraft]\nIxx_kgm2 = 2.5\nrho_kg_m3 = 1.225\n[speed]\ninitial_m_s = 40\n"
             "[reference.1]\nkind = square\nt_s = 0\nduration_s = 20\namplitude_deg_s = 2\n"
             "period_s = 10\n"
             "[controller]\nkp_per_s = 8\nki_per_s2 = 0\nschedule_k = 0\n"
             "[actuator]\ntau_s = 0\n"
             "[linear]\nL_p_per_s = -4\nL_dte_per_s2 = 60\n");
    saw_scenario sc;
    saw_error err = {0};
    saw_sim *sim = make(&sc, txt, &err);
    saw_sim_metrics m;
    cr_assert_eq(saw_sim_run(sim, 1, 0, NULL, NULL, &m, &err), SAW_OK, "%s", err.msg);
    cr_assert_eq(m.n_windows, 4);
    /* P control: steady state Kp/(Kp - Lp) = 2/3 of the level -> the error is 1/3 of the
     * level; for the first step (jump 2) that is 0.67 deg/s > 10 %: never settles; later
     * jumps are 4 deg/s, band 0.4, steady error 0.67: never settles either */
    for (int i = 0; i < 4; i++)
        cr_expect(isinf(m.win[i].settle_s), "window %d settle %g", i, m.win[i].settle_s);
    cr_expect_eq(m.n_tracked, 0);
    cr_expect_float_eq(m.win[1].jump_deg_s, -4.0, 1e-12);
    cr_expect_float_eq(m.win[1].t0_s, 5.0, 1e-12);
    saw_sim_free(sim);
    saw_scenario_free(&sc);

    /* with PI it settles: time to enter the 10 % band of the closed-loop response */
    snprintf(txt, sizeof txt,
             "[sim]\ndt_s = 0.001\nduration_s = 20\nstrategy = te\naero = linear\n"
             "[aircraft]\nIxx_kgm2 = 2.5\nrho_kg_m3 = 1.225\n[speed]\ninitial_m_s = 40\n"
             "[reference.1]\nkind = square\nt_s = 0\nduration_s = 20\namplitude_deg_s = 2\n"
             "period_s = 10\n"
             "[controller]\nkp_per_s = 20\nki_per_s2 = 30\nschedule_k = 0\n"
             "[actuator]\ntau_s = 0\n"
             "[linear]\nL_p_per_s = -4\nL_dte_per_s2 = 60\n");
    sim = make(&sc, txt, &err);
    cr_assert_eq(saw_sim_run(sim, 1, 0, NULL, NULL, &m, &err), SAW_OK, "%s", err.msg);
    cr_expect_eq(m.n_tracked, 4);
    /* first window: analytic crossing of 0.9 r by the PI response (overdamped here) */
    double t90 = 0;
    for (double t = 0; t < 5; t += 1e-4) {
        double pa, phia;
        analytic(20, 30, 1, t, &pa, &phia);
        if (pa < 0.9)
            t90 = t;
    }
    cr_expect(fabs(m.win[0].settle_s - t90) < 2e-3, "settle %g vs analytic %g",
              m.win[0].settle_s, t90);
    saw_sim_free(sim);
    saw_scenario_free(&sc);
}

Test(sim, dispersions_scale_inertia_and_effectiveness)
{
    /* with P control, steady state p = Kp cs r / (Kp cs - Lp ds): check ctrl/damp scales */
    saw_scenario sc;
    saw_error err = {0};
    saw_sim *sim = make(&sc, lin_text("te", 1e-3, 8, 0, 6.0, NULL), &err);
    saw_sim_dispersion d;
    saw_sim_dispersion_nominal(&d);
    d.ctrl_scale = 0.5;
    d.damp_scale = 2.0;
    d.ixx_scale = 1.3;
    size_t nr = saw_sim_trace_rows(&sc);
    saw_sim_trace tr = {calloc(nr * SAW_SIM_NCOL, sizeof(double)), nr, 0, 0};
    saw_sim_metrics m;
    cr_assert_eq(saw_sim_run(sim, 1, 0, &d, &tr, &m, &err), SAW_OK, "%s", err.msg);
    double pend = tr.rows[(nr - 1) * SAW_SIM_NCOL + SAW_SIM_C_P];
    double expect = 8 * 0.5 * 2 / (8 * 0.5 - LP * 2.0);
    cr_expect_float_eq(pend, expect, 1e-6, "p_end %g vs %g", pend, expect);
    free(tr.rows);
    saw_sim_free(sim);
    saw_scenario_free(&sc);
}

Test(sim, create_refuses_missing_pieces)
{
    saw_scenario sc;
    saw_error err = {0};
    /* table mode without a table */
    cr_assert_eq(saw_scenario_parse(&sc, "[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n",
                                    "a.ini", &err),
                 SAW_OK, "%s", err.msg);
    saw_sim_options o;
    saw_sim_options_default(&o);
    saw_sim *sim = NULL;
    cr_expect_eq(saw_sim_create(&sim, &sc, &o, &err), SAW_E_INVAL);
    cr_expect(strstr(err.msg, "needs a table"), "%s", err.msg);
    cr_expect_null(sim);
    saw_scenario_free(&sc);
    /* linear without Ixx */
    cr_assert_eq(saw_scenario_parse(&sc,
                                    "[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n"
                                    "aero = linear\n[aircraft]\nrho_kg_m3 = 1.2\n"
                                    "[linear]\nL_p_per_s = -3\nL_dte_per_s2 = 10\n",
                                    "b.ini", &err),
                 SAW_OK, "%s", err.msg);
    cr_expect_eq(saw_sim_create(&sim, &sc, &o, &err), SAW_E_INVAL);
    cr_expect(strstr(err.msg, "Ixx_kgm2"), "%s", err.msg);
    saw_scenario_free(&sc);
    /* le strategy with zero LE effectiveness */
    cr_assert_eq(saw_scenario_parse(&sc,
                                    "[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n"
                                    "aero = linear\nstrategy = le\n[aircraft]\nrho_kg_m3 = 1.2\n"
                                    "Ixx_kgm2 = 2\n[linear]\nL_p_per_s = -3\nL_dte_per_s2 = 10\n",
                                    "c.ini", &err),
                 SAW_OK, "%s", err.msg);
    cr_expect_eq(saw_sim_create(&sim, &sc, &o, &err), SAW_E_DOMAIN);
    cr_expect(strstr(err.msg, "LE effectiveness"), "%s", err.msg);
    saw_scenario_free(&sc);
}
