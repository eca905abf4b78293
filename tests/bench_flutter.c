/* bench_flutter.c -- cost of the default wing's linear flutter analysis on one thread
 * (docs/flutter.md §6): the whole analysis of `saw-gen flutter` (modes, strips and section,
 * p-k over every branch and every speed of 1:1:150 m/s, flutter refinement, divergence, mode
 * count converged: N = 4 then 6) -- target <= 100 ms -- and its parts. */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "saw/cli.h"
#include "saw/config.h"
#include "saw/flutter.h"

#define REPS 10

static int fail(const char *what, const saw_error *e)
{
    fprintf(stderr, "bench_flutter: %s: %s\n", what, e->msg);
    return 1;
}

int main(void)
{
    omp_set_num_threads(1);
    saw_wing *w = calloc(1, sizeof *w);
    saw_error err;
    if (!w || saw_config_load(w, "tables/default.ini", &err))
        return fail("tables/default.ini", &err);
    saw_flutter_options o;
    saw_flutter_options_default(&o);
    o.v1_m_s = w->v_max_m_s;

    /* the whole analysis, as saw-gen flutter runs it (best of REPS: the machine is shared) */
    double best = 1e30, V = 0, hz = 0;
    int modes = 0, steps = 0;
    long iters = 0;
    for (int r = 0; r < REPS; r++) {
        const double t0 = saw_cli_now();
        saw_flutter *f = NULL;
        saw_flutter_result res;
        saw_flutter_convergence c;
        double vd;
        if (saw_flutter_wing_converged(w, -1, &o, SAW_FLUTTER_CONV_TOL, &f, &res, &c, &err) ||
            saw_flutter_divergence(f, &vd, &err))
            return fail("analysis", &err);
        const double t = saw_cli_now() - t0;
        best = t < best ? t : best;
        V = res.flutter_m_s;
        hz = res.flutter_hz;
        modes = saw_flutter_n(f);
        steps = c.n_steps;
        iters = res.iterations;
        saw_flutter_result_free(&res);
        saw_flutter_free(f);
    }

    /* parts at the converged count: building the reduced system, one p-k sweep, one k sweep */
    double t_make = 1e30, t_pk = 1e30, t_k = 1e30;
    for (int r = 0; r < REPS; r++) {
        double t0 = saw_cli_now();
        saw_flutter *f = NULL;
        if (saw_flutter_create_from_wing(&f, w, modes, -1, &err))
            return fail("create", &err);
        double t = saw_cli_now() - t0;
        t_make = t < t_make ? t : t_make;
        saw_flutter_result res;
        for (int m = 0; m < 2; m++) {
            o.method = m ? SAW_FLUTTER_K : SAW_FLUTTER_PK;
            t0 = saw_cli_now();
            if (saw_flutter_solve(f, &o, &res, &err))
                return fail("solve", &err);
            t = saw_cli_now() - t0;
            double *tm = m ? &t_k : &t_pk;
            *tm = t < *tm ? t : *tm;
            saw_flutter_result_free(&res);
        }
        saw_flutter_free(f);
    }
    const char *obt = getenv("OPENBLAS_NUM_THREADS");
    printf(
        "bench_flutter: %ld cores online, 1 OpenMP thread, OPENBLAS_NUM_THREADS=%s, best of %d\n",
        sysconf(_SC_NPROCESSORS_ONLN), obt ? obt : "(unset)", REPS);
    printf(
        "  default wing, whole analysis (%d counts up to %d modes, %.0f speeds x every branch):\n",
        steps, modes, (o.v1_m_s - o.v0_m_s) / o.dv_m_s + 1);
    printf("                                      %8.1f ms   (target <= 100 ms)  V_F %.2f m/s, "
           "%.3f Hz\n",
           1e3 * best, V, hz);
    printf("  reduced system, %d modes (beam modes, section, strips):  %8.2f ms\n", modes,
           1e3 * t_make);
    printf(
        "  p-k sweep, %d modes:                  %8.1f ms   (%ld root iterations, %.2f us each)\n",
        modes, 1e3 * t_pk, iters, 1e6 * t_pk / (double)iters);
    printf("  k-method sweep, %d modes, %d k:      %8.1f ms\n", modes, o.n_k, 1e3 * t_k);
    saw_config_free(w);
    free(w);
    return 0;
}
