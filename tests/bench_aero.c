/*
 * bench_aero.c -- cost of one static aeroelastic solve on the default wing (README, Performance):
 * median wall time per converged solve over a spread of grid points (prepared sections, cold
 * start d0 = 0), Newton iterations, and the split between section evaluation, assembly of
 * loads/tangent, and LU factorization + solves. Also: warm-started solves, the fixed-point
 * method, and the one-off cost of preparing a (tef, lef) pair (5 panel factorizations).
 * The medians are of solves with the solver's timing off (its clock reads are not part of a
 * solve); the split comes from a second pass with it on. Wall medians per solve; CPU time per
 * set of solves (a read of the thread CPU clock costs ~1.6 us on a virtual machine, a fifth
 * of a solve: one read per set, divided by its solves), best of 3 passes (the machine is
 * shared). The band LU is also timed on its own: factor and
 * solves of a 45-dof tangent-shaped band (docs/performance.md).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_env.h"
#include "saw/aero.h"
#include "saw/band.h"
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

/* Benchmark point k of NPT: a spread over alpha and speed, the (tef, lef) pair k % 9 of
 * tp, lp (clean when they are NULL). */
static saw_aero_point bench_point(const double *tp, const double *lp, int k)
{
    saw_aero_point pt = {tp ? tp[k % 9] : 0.0,
                         lp ? lp[k % 9] : 0.0,
                         -4.0 + 14.0 * ((k * 7) % 40) / 39.0,
                         20.0 + 80.0 * ((k * 13) % 50) / 49.0,
                         0.0,
                         0.0};
    return pt;
}

/* The NPT benchmark points solved from rest, each followed (with_warm) by the point 2 m/s
 * faster warm-started from it: the set's thread CPU time, with one clock read on each side. */
static int point_set(saw_aero_solver *s, const double *tp, const double *lp, int with_warm,
                     double *cpu_s, saw_error *err)
{
    const double a = bench_thread_cpu();
    for (int k = 0; k < NPT; k++) {
        saw_aero_point pt = bench_point(tp, lp, k);
        saw_aero_result r;
        if (saw_aero_solve(s, &pt, NULL, &r, err))
            return 1;
        if (with_warm) {
            pt.speed_m_s += 2.0;
            if (saw_aero_solve(s, &pt, saw_aero_solver_state(s), &r, err))
                return 1;
        }
    }
    *cpu_s = bench_thread_cpu() - a;
    return 0;
}

/* CPU per cold solve and per warm solve (the pair set less the cold set), best of 3. */
static int cold_warm_cpu(saw_aero_solver *s, const double *tp, const double *lp, double *cold_s,
                         double *warm_s, saw_error *err)
{
    *cold_s = *warm_s = INFINITY;
    for (int pass = 0; pass < 3; pass++) {
        double c, p;
        if (point_set(s, tp, lp, 0, &c, err) || point_set(s, tp, lp, 1, &p, err))
            return 1;
        *cold_s = fmin(*cold_s, c / NPT);
        *warm_s = fmin(*warm_s, (p - c) / NPT);
    }
    return 0;
}

/* Along speed lines as the sweep walks them: each line cold at 20 m/s, then every 2 m/s
 * to 100 warm-started from the previous speed's state (which the solver extrapolates
 * along speed: saw/aero.h). CPU per warm solve: all lines' time less that of their
 * first (cold) points solved on their own, over the warm solves; best of 3. */
static int along_lines(saw_aero_solver *s, const saw_aero_model *m, const double *tp,
                       const double *lp, double *best_line, long *line_it, long *line_n,
                       saw_error *err)
{
    enum { LV = 41, LN = 9 * 5 };
    const int nd = saw_aero_model_ndof(m);
    double *prev = malloc((size_t)nd * sizeof *prev);
    if (!prev)
        return 1;
    *best_line = INFINITY;
    for (int pass = 0; pass < 3; pass++) {
        *line_it = *line_n = 0;
        double a = bench_thread_cpu();
        for (int l = 0; l < LN; l++) {
            saw_aero_point pt = {tp[l % 9], lp[l % 9], -4.0 + 3.5 * (l / 9), 20.0, 0.0, 0.0};
            saw_aero_result r;
            if (saw_aero_solve(s, &pt, NULL, &r, err)) {
                free(prev);
                return 1;
            }
        }
        const double t_first = bench_thread_cpu() - a;
        a = bench_thread_cpu();
        for (int l = 0; l < LN; l++)
            for (int iv = 0; iv < LV; iv++) {
                saw_aero_point pt = {tp[l % 9],       lp[l % 9], -4.0 + 3.5 * (l / 9),
                                     20.0 + 2.0 * iv, 0.0,       0.0};
                saw_aero_result r;
                if (saw_aero_solve(s, &pt, iv ? prev : NULL, &r, err)) {
                    free(prev);
                    return 1;
                }
                memcpy(prev, saw_aero_solver_state(s), (size_t)nd * sizeof *prev);
                if (iv) {
                    *line_it += r.iterations;
                    (*line_n)++;
                }
            }
        const double t_all = bench_thread_cpu() - a;
        *best_line = fmin(*best_line, (t_all - t_first) / (double)*line_n);
    }
    free(prev);
    return 0;
}

/* The same cold and warm solves with the vortex-lattice wing loads (docs/theory.md §3.1):
 * medians of CPU time, best of 3; strip_warm_s and strip_line_s for the ratios. */
static int vlm_rows(saw_wing *w, const double *tp, const double *lp, double strip_warm_s,
                    double strip_line_s)
{
    saw_error err;
    const int method = w->method;
    w->aero_model = SAW_AERO_MODEL_VLM;
    w->method = SAW_METHOD_NEWTON;
    saw_aero_model *m;
    saw_aero_solver *s;
    double t0 = now();
    if (saw_aero_model_create(&m, w, &err) || saw_aero_solver_create(&s, m, &err) ||
        saw_aero_model_prepare(m, 9, tp, lp, &err)) {
        fprintf(stderr, "bench_aero: vlm: %s\n", err.msg);
        return 1;
    }
    const double t_model = now() - t0;
    long iters = 0, conv = 0;
    for (int k = 0; k < NPT; k++) { /* the iteration count, untimed */
        saw_aero_point pt = bench_point(tp, lp, k);
        saw_aero_result r;
        if (saw_aero_solve(s, &pt, NULL, &r, &err)) {
            fprintf(stderr, "bench_aero: vlm: %s\n", err.msg);
            return 1;
        }
        if (r.status == SAW_AERO_CONVERGED) {
            conv++;
            iters += r.iterations;
        }
    }
    double best_cold, best_warm, best_line;
    long line_it, line_n;
    if (cold_warm_cpu(s, tp, lp, &best_cold, &best_warm, &err) ||
        along_lines(s, m, tp, lp, &best_line, &line_it, &line_n, &err)) {
        fprintf(stderr, "bench_aero: vlm: %s\n", err.msg);
        return 1;
    }
    printf("  vlm (%d sections, lattice %d x %d): model create %.1f ms; Newton cold %.1f us CPU "
           "(mean, best of 3; %.2f iterations; base states from the solver's cache), warm "
           "%.1f us CPU = %.2f x strip\n",
           w->n_sections, w->n_sections * (w->vlm_strips ? w->vlm_strips : 4),
           w->vlm_chord_panels ? w->vlm_chord_panels : 6, 1e3 * t_model, 1e6 * best_cold,
           conv ? (double)iters / conv : 0.0, 1e6 * best_warm, best_warm / strip_warm_s);
    printf("  vlm along speed lines (sweep order, warm from the previous speed): %.1f us CPU "
           "(mean, best of 3), %.2f iterations mean = %.2f x strip's\n",
           1e6 * best_line, line_n ? (double)line_it / line_n : 0.0, best_line / strip_line_s);
    saw_aero_solver_free(s);
    saw_aero_model_free(m);
    w->aero_model = SAW_AERO_MODEL_STRIP;
    w->method = method;
    return 0;
}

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
    double best_cold = INFINITY, best_warm = INFINITY, best_ccold, best_cwarm;
    long iters = 0, conv = 0;
    saw_aero_timing tm;
    for (int pass = 0; pass < 4; pass++) {
        const int timed = pass == 3; /* the split: timing on, medians not kept */
        saw_aero_solver_set_timing(s, timed);
        iters = conv = 0;
        for (int k = 0; k < NPT; k++) {
            saw_aero_point pt = bench_point(tp, lp, k);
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
        if (timed)
            break;
        qsort(times, NPT, sizeof *times, cmp);
        qsort(warm, NPT, sizeof *warm, cmp);
        best_cold = fmin(best_cold, times[NPT / 2]);
        best_warm = fmin(best_warm, warm[NPT / 2]);
    }
    saw_aero_solver_get_timing(s, &tm);
    saw_aero_solver_set_timing(s, 0);
    if (cold_warm_cpu(s, tp, lp, &best_ccold, &best_cwarm, &err)) {
        fprintf(stderr, "bench_aero: %s\n", err.msg);
        return 1;
    }
    const double tot = tm.section_s + tm.assembly_s + tm.factor_s;

    /* Along speed lines as the sweep walks them (along_lines). */
    double best_line;
    long line_it, line_n;
    if (along_lines(s, m, tp, lp, &best_line, &line_it, &line_n, &err)) {
        fprintf(stderr, "bench_aero: %s\n", err.msg);
        return 1;
    }

    /* The band LU alone, on a tangent-shaped band (45 dofs, 5 + 5 diagonals, diagonally
     * dominant as the stiffness makes the tangent: no interchanges), best of 20 x 2000. */
    enum { BN = 45, BKL = 5, BKU = 5, BLD = 2 * BKL + BKU + 1 };
    static double A0[BLD * BN], A1[BLD * BN], rhs[4 * BN];
    int piv[BN];
    unsigned long long seed = 12345;
    for (int j = 0; j < BN; j++)
        for (int i = j - BKU; i <= j + BKL; i++)
            if (i >= 0 && i < BN) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                A0[(BKL + BKU + i - j) + j * BLD] =
                    (double)(seed >> 11) * 0x1.0p-53 - 0.5 + (i == j ? 20.0 : 0.0);
            }
    double t_fac = INFINITY, t_s1 = INFINITY, t_s4 = INFINITY;
    for (int rep = 0; rep < 20; rep++) {
        double a = bench_thread_cpu();
        for (int k = 0; k < 2000; k++) {
            memcpy(A1, A0, sizeof A1);
            saw_band_factor(BN, BKL, BKU, A1, BLD, piv);
        }
        t_fac = fmin(t_fac, (bench_thread_cpu() - a) / 2000);
        a = bench_thread_cpu();
        for (int k = 0; k < 2000; k++) {
            for (int i = 0; i < BN; i++)
                rhs[i] = 1.0 + i;
            saw_band_solve(BN, BKL, BKU, 1, A1, BLD, piv, rhs, BN);
        }
        t_s1 = fmin(t_s1, (bench_thread_cpu() - a) / 2000);
        a = bench_thread_cpu();
        for (int k = 0; k < 2000; k++) {
            for (int i = 0; i < 4 * BN; i++)
                rhs[i] = 1.0 + i;
            saw_band_solve(BN, BKL, BKU, 4, A1, BLD, piv, rhs, BN);
        }
        t_s4 = fmin(t_s4, (bench_thread_cpu() - a) / 2000);
    }
    /* (the memcpy of the band, 5.6 kB, is inside the factor figure, as in a solve) */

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
        saw_aero_point pt = bench_point(NULL, NULL, k);
        saw_aero_result r;
        double a = now();
        saw_aero_solve(sf, &pt, NULL, &r, &err);
        tfp[k] = now() - a;
        if (r.status == SAW_AERO_CONVERGED)
            fp_it += r.iterations, fp_n++;
    }
    qsort(tfp, NPT, sizeof *tfp, cmp);

    bench_print_machine("bench_aero");
    printf("  SIMD: generator compiled for the baseline ISA (x86-64: sse2; no run-time kernel "
           "choice), %s\n",
           bench_blas_core());
    printf("  default wing, %d beams, %d dofs, %d panel nodes\n", w->n_sections,
           saw_aero_model_ndof(m), w->panels);
    printf("  model create (beam + clean section)     %8.2f ms\n", 1e3 * t_model);
    printf("  prepare 8 (tef, lef) pairs, 5 sections each (OpenMP): %8.2f ms wall per pair\n",
           1e3 * t_prep);
    printf(
        "  Newton solve, cold start: median %7.1f us wall, %7.1f us CPU (mean, best of 3), %ld/%d "
        "converged, "
        "%.2f iterations mean\n",
        1e6 * best_cold, 1e6 * best_ccold, conv, NPT, conv ? (double)iters / conv : 0.0);
    printf("  Newton solve, warm start (a cold solve, then +2 m/s): median %7.1f us wall, %7.1f us "
           "CPU "
           "(mean, best of 3)\n",
           1e6 * best_warm, 1e6 * best_cwarm);
    printf("  Newton solve along speed lines (sweep order, warm from the previous speed): "
           "%7.1f us CPU (mean, best of 3), %.2f iterations mean  (target <= 8 us)\n",
           1e6 * best_line, line_n ? (double)line_it / line_n : 0.0);
    printf("  cost split (timed pass, all %ld load evaluations, %ld LU): sections %.0f%%, assembly "
           "%.0f%%, "
           "LU+solves %.0f%%\n",
           tm.n_eval, tm.n_factor, 100 * tm.section_s / tot, 100 * tm.assembly_s / tot,
           100 * tm.factor_s / tot);
    printf(
        "    per evaluation: sections %.2f us, assembly %.2f us; per LU (incl. solves) %.2f us\n",
        1e6 * tm.section_s / tm.n_eval, 1e6 * tm.assembly_s / tm.n_eval,
        1e6 * tm.factor_s / tm.n_factor);
    printf("  band LU alone (45 dofs, kl = ku = 5; CPU, best of 20): factor %.0f ns, solve 1 rhs "
           "%.0f ns, "
           "4 rhs %.0f ns  (target factor + solve <= 1 us)\n",
           1e9 * t_fac, 1e9 * t_s1, 1e9 * t_s4);
    printf("  fixed point (eq. 3), cold start: median %7.1f us, %.1f iterations mean (%ld/%d "
           "converged)\n",
           1e6 * tfp[NPT / 2], fp_n ? (double)fp_it / fp_n : 0.0, fp_n, NPT);
    printf("  => a 142k-point sweep: ~%.1f s of solves on one core (warm along speed lines)\n",
           142065.0 * best_line);
    if (vlm_rows(w, tp, lp, best_cwarm, best_line))
        return 1;
    saw_aero_solver_free(sf);
    saw_aero_model_free(mf);
    saw_aero_model_free(m);
    saw_config_free(w);
    free(w);
    return 0;
}
