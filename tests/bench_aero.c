/*
 * bench_aero.c -- cost of one static aeroelastic solve on the default wing (README, Performance):
 * median wall time per converged solve over a spread of grid points (prepared sections, cold
 * start d0 = 0), Newton iterations, and the split between section evaluation, assembly of
 * loads/tangent, and LU factorization + solves. Also: warm-started solves, the fixed-point
 * method, and the one-off cost of preparing a (tef, lef) pair (5 panel factorizations).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "saw/aero.h"
#include "saw/config.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define NPT 400

int main(void)
{
    saw_wing *w = calloc(1, sizeof *w);
    saw_error err;
    if (!w || saw_config_load(w, "tables/default.ini", &err)) {
        fprintf(stderr, "bench_aero: %s\n", w ? err.msg : "out of memory");
        return 1;
    }
    saw_aero_model *m;
    saw_aero_solver *s;
    const double tef[3] = {-10, 0, 10}, lef[3] = {-10, 0, 10};
    double tp[9], lp[9];
    for (int i = 0; i < 9; i++)
        tp[i] = tef[i % 3], lp[i] = lef[i / 3];
    double t0 = now();
    if (saw_aero_model_create(&m, w, &err) || saw_aero_solver_create(&s, m, &err)) {
        fprintf(stderr, "bench_aero: %s\n", err.msg);
        return 1;
    }
    const double t_model = now() - t0;
    t0 = now();
    if (saw_aero_model_prepare(m, 9, tp, lp, &err)) {
        fprintf(stderr, "bench_aero: %s\n", err.msg);
        return 1;
    }
    const double t_prep = (now() - t0) / 8.0; /* (0,0) existed: 8 new pairs */

    static double times[NPT], warm[NPT];
    long iters = 0, conv = 0;
    saw_aero_solver_set_timing(s, 1);
    for (int k = 0; k < NPT; k++) {
        saw_aero_point pt = {tp[k % 9], lp[k % 9], -4.0 + 14.0 * ((k * 7) % 40) / 39.0,
                             20.0 + 80.0 * ((k * 13) % 50) / 49.0, 0.0, 0.0};
        saw_aero_result r;
        double a = now();
        if (saw_aero_solve(s, &pt, NULL, &r, &err)) {
            fprintf(stderr, "bench_aero: %s\n", err.msg);
            return 1;
        }
        times[k] = now() - a;
        if (r.status == SAW_AERO_CONVERGED) {
            conv++;
            iters += r.iterations;
        }
        /* warm start from the solution of a neighbouring speed */
        pt.speed_m_s += 2.0;
        a = now();
        saw_aero_solve(s, &pt, saw_aero_solver_state(s), &r, &err);
        warm[k] = now() - a;
    }
    saw_aero_timing tm;
    saw_aero_solver_get_timing(s, &tm);
    qsort(times, NPT, sizeof *times, cmp);
    qsort(warm, NPT, sizeof *warm, cmp);
    const double tot = tm.section_s + tm.assembly_s + tm.factor_s;

    saw_aero_solver_free(s);
    w->method = SAW_METHOD_FIXED_POINT;
    saw_aero_model *mf;
    saw_aero_solver *sf;
    if (saw_aero_model_create(&mf, w, &err) || saw_aero_solver_create(&sf, mf, &err)) {
        fprintf(stderr, "bench_aero: %s\n", err.msg);
        return 1;
    }
    static double tfp[NPT];
    long fp_it = 0, fp_n = 0;
    for (int k = 0; k < NPT; k++) {
        saw_aero_point pt = {0, 0, -4.0 + 14.0 * ((k * 7) % 40) / 39.0, 20.0 + 80.0 * ((k * 13) % 50) / 49.0, 0, 0};
        saw_aero_result r;
        double a = now();
        saw_aero_solve(sf, &pt, NULL, &r, &err);
        tfp[k] = now() - a;
        if (r.status == SAW_AERO_CONVERGED)
            fp_it += r.iterations, fp_n++;
    }
    qsort(tfp, NPT, sizeof *tfp, cmp);

    printf("bench_aero: default wing, %d beams, %d dofs, %d panel nodes; %ld cores online\n", w->n_sections,
           saw_aero_model_ndof(m), w->panels, sysconf(_SC_NPROCESSORS_ONLN));
    printf("  model create (beam + clean section)     %8.2f ms\n", 1e3 * t_model);
    printf("  prepare 8 (tef, lef) pairs, 5 sections each (OpenMP): %8.2f ms wall per pair\n", 1e3 * t_prep);
    printf("  Newton solve, cold start: median %7.1f us  (p10 %.1f, p90 %.1f), %ld/%d converged, "
           "%.2f iterations mean\n",
           1e6 * times[NPT / 2], 1e6 * times[NPT / 10], 1e6 * times[9 * NPT / 10], conv, NPT,
           conv ? (double)iters / conv : 0.0);
    printf("  Newton solve, warm start: median %7.1f us\n", 1e6 * warm[NPT / 2]);
    printf("  cost split (all %ld load evaluations, %ld LU): sections %.0f%%, assembly %.0f%%, "
           "LU+solves %.0f%%\n",
           tm.n_eval, tm.n_factor, 100 * tm.section_s / tot, 100 * tm.assembly_s / tot, 100 * tm.factor_s / tot);
    printf("    per evaluation: sections %.2f us, assembly %.2f us; per LU (incl. solves) %.2f us\n",
           1e6 * tm.section_s / tm.n_eval, 1e6 * tm.assembly_s / tm.n_eval, 1e6 * tm.factor_s / tm.n_factor);
    printf("  fixed point (eq. 3), cold start: median %7.1f us, %.1f iterations mean (%ld/%d converged)\n",
           1e6 * tfp[NPT / 2], fp_n ? (double)fp_it / fp_n : 0.0, fp_n, NPT);
    printf("  => a 142k-point sweep: ~%.1f s of solves on one core\n", 142000.0 * times[NPT / 2]);
    saw_aero_solver_free(sf);
    saw_aero_model_free(mf);
    saw_aero_model_free(m);
    saw_config_free(w);
    free(w);
    return 0;
}
