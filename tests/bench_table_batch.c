/* bench_table_batch.c -- ns per point of saw_table_interp_batch (the bindings' lookup: all
 * 18 outputs of 10^6 points into 18 arrays, prefetching the cells of the points ahead)
 * against a loop of saw_table_interp calls over the same points storing the same outputs,
 * on the default table (SAW_DEFAULT_TABLE): random points, and bench_table's trajectory (a
 * batch along it overlaps the queries' dependency chains). Thread CPU time, best of 5. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "saw/table.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double urand(void) /* xorshift64*: uniform in [0,1) */
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

/* Best-of-5 thread CPU per point of the batch call and of the loop of single calls. */
static void time_points(const saw_table *t, size_t n, double *const x[SAW_TABLE_NAXES],
                        double *const out[SAW_TABLE_NOUT], int32_t *fl, double *batch_s,
                        double *loop_s, double *sum)
{
    const size_t st[SAW_TABLE_NAXES] = {1, 1, 1, 1};
    saw_error e;
    *batch_s = *loop_s = 1e30;
    for (int r = 0; r < 5; r++) {
        saw_table_cursor c;
        saw_table_cursor_init(&c, 0);
        double t0 = cpu_now();
        saw_table_interp_batch(t, &c, n, (const double *const *)x, st, out, fl, NULL, &e);
        double t1 = cpu_now();
        *sum += out[0][n / 2];
        if (t1 - t0 < *batch_s)
            *batch_s = t1 - t0;
        saw_table_cursor_init(&c, 0);
        t0 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            const double xi[SAW_TABLE_NAXES] = {x[0][i], x[1][i], x[2][i], x[3][i]};
            double y[SAW_TABLE_NOUT];
            fl[i] = saw_table_interp(t, &c, xi, y);
            for (int k = 0; k < SAW_TABLE_NOUT; k++)
                out[k][i] = y[k];
        }
        t1 = cpu_now();
        *sum += out[0][n / 3];
        if (t1 - t0 < *loop_s)
            *loop_s = t1 - t0;
    }
    *batch_s /= (double)n;
    *loop_s /= (double)n;
}

int main(void)
{
    const char *path = getenv("SAW_DEFAULT_TABLE");
    saw_table *t = NULL;
    saw_error e;
    if (saw_table_load(&t, path ? path : "tables/default.h5", NULL, &e) != SAW_OK) {
        fprintf(stderr, "bench_table_batch: %s\n", e.msg);
        return 1;
    }
    const size_t n = 1000000;
    double *x[SAW_TABLE_NAXES];
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const double *v = saw_table_axis(t, a);
        const double lo = v[0], hi = v[saw_table_axis_len(t, a) - 1];
        x[a] = malloc(n * sizeof(double));
        for (size_t i = 0; i < n; i++)
            x[a][i] = lo + (hi - lo) * urand();
    }
    double *o = malloc(n * SAW_TABLE_NOUT * sizeof *o), *out[SAW_TABLE_NOUT];
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        out[k] = o + (size_t)k * n;
    int32_t *fl = malloc(n * sizeof *fl);
    memset(o, 0, n * SAW_TABLE_NOUT * sizeof *o); /* first touch outside the timing */
    memset(fl, 0, n * sizeof *fl);
    double best_batch, best_loop, traj_batch, traj_loop, check = 0;
    time_points(t, n, x, out, fl, &best_batch, &best_loop, &check);
    /* bench_table's trajectory: a roll manoeuvre sampled at 1 kHz, deflections and alpha
     * varying smoothly, the speed ramping 40 -> 72 m/s */
    for (size_t i = 0; i < n; i++) {
        const double tt = 50.0 * (double)i / (double)n;
        x[0][i] = 8 * sin(0.7 * tt);
        x[1][i] = 6 * sin(0.3 * tt + 1);
        x[2][i] = 3 + 2 * sin(0.2 * tt);
        x[3][i] = 40 + 32 * tt / 50;
    }
    time_points(t, n, x, out, fl, &traj_batch, &traj_loop, &check);
    printf("bench_table_batch: %ld cores online, load average ", sysconf(_SC_NPROCESSORS_ONLN));
    double la[1];
    if (getloadavg(la, 1) == 1)
        printf("%.2f", la[0]);
    printf("; kernel %s\n", saw_table_kernel(t));
    printf("10^6 points, all 18 outputs into 18 arrays:  random points  along a trajectory\n");
    printf("  saw_table_interp_batch (prefetching)  %8.1f ns %13.1f ns per point\n",
           best_batch * 1e9, traj_batch * 1e9);
    printf("  loop of saw_table_interp              %8.1f ns %13.1f ns per point\n",
           best_loop * 1e9, traj_loop * 1e9);
    printf("(checksum %g)\n", check);
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        free(x[a]);
    free(o);
    free(fl);
    saw_table_free(t);
    return 0;
}
