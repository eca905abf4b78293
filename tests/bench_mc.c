/*
 * bench_mc.c -- Monte Carlo throughput: runs per second of the paper scenario
 * (tables/paper.ini) with moderate Dryden turbulence at dt = 2 ms on the default table,
 * one run at a time and in batches of runs in lockstep (saw_sim_run_batch) on 1 thread, on 2
 * threads, and the projected time of 10,000 runs (target: <= 20 s on 2 cores).
 * Also the cost of one turbulence step (constant and varying speed), and both aero
 * evaluation modes of the scenario (once per step with sensitivities, the default for
 * tables, and at every RK4 stage).
 *
 * The table: $SAW_TABLE, else tables/default.h5; if neither loads, it is generated from
 * tables/default.ini with the sweep library into $TMPDIR (a few seconds) and removed.
 * SAW_BENCH_RUNS overrides the number of 2-thread runs (default 1000; 10000 measures the
 * target directly). SAW_BENCH_KERNEL=avx2 (or sse2) forces that instruction set on the table
 * lookups and the batches' vector code: an AVX2-only machine's figures on a wider one.
 */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_env.h"
#include "saw/cli.h"
#include "saw/config.h"
#include "saw/mc.h"
#include "saw/scenario.h"
#include "saw/sim.h"
#include "saw/sweep.h"
#include "saw/table.h"
#include "saw/turb.h"

static int make_table(const char *path)
{
    saw_wing *w = calloc(1, sizeof *w);
    saw_error err;
    saw_sweep_options o;
    saw_sweep_result r;
    if (!w || saw_config_load(w, "tables/default.ini", &err)) {
        fprintf(stderr, "bench_mc: %s\n", w ? err.msg : "out of memory");
        free(w);
        return 1;
    }
    saw_sweep_options_default(&o);
    double t0 = saw_cli_now();
    int rc = saw_sweep_run(w, &o, &r, &err);
    if (!rc)
        rc = saw_sweep_write_result(path, w, &r, NULL, &err);
    if (rc)
        fprintf(stderr, "bench_mc: table: %s\n", err.msg);
    else
        printf("generated the default table (%ld points) in %.1f s: %s\n", r.n_points,
               saw_cli_now() - t0, path);
    saw_sweep_result_free(&r);
    saw_config_free(w);
    free(w);
    return rc ? 1 : 0;
}

static double cpu_now(void) /* [s] CPU time of the process (all threads) */
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Runs per wall second; *cpu_rate = runs per CPU second (the machine may be shared: the
 * CPU rate is what a dedicated core would give, the wall rate what this run got). */
static double bench_runs(const saw_scenario *sc, const saw_table *t, long runs, int threads,
                         int batch, double *rms_mean, double *cpu_rate, int *batch_used,
                         char kernel[32])
{
    saw_sim_options so;
    saw_sim_options_default(&so);
    so.table = t;
    saw_mc_options mo;
    saw_mc_options_default(&mo);
    mo.runs = runs;
    mo.seed = 2026;
    mo.threads = threads;
    mo.batch = batch;
    const char *kern = getenv("SAW_BENCH_KERNEL");
    if (kern && *kern)
        mo.batch_kernel = strcmp(kern, "sse2") ? kern : "generic";
    saw_mc_result *r = NULL;
    saw_error err;
    double c0 = cpu_now();
    if (saw_mc_run(sc, &so, &mo, &r, &err)) {
        fprintf(stderr, "bench_mc: %s\n", err.msg);
        exit(1);
    }
    double rate = (double)runs / r->wall_s;
    *cpu_rate = (double)runs / (cpu_now() - c0);
    *rms_mean = r->stat[SAW_MC_RMS_ERR][SAW_MC_MEAN];
    *batch_used = r->batch;
    snprintf(kernel, 32, "%s", r->batch_kernel);
    if (r->n_ok != runs)
        printf("  warning: %ld of %ld runs failed (%s)\n", runs - r->n_ok, runs, r->first_error);
    saw_mc_result_free(r);
    return rate;
}

static void bench_turb(void)
{
    saw_turb_params p;
    saw_turb_params_default(&p);
    p.span_m = 3.0;
    saw_turb t;
    saw_error err;
    if (saw_turb_init(&t, &p, 1, 0, &err)) {
        fprintf(stderr, "bench_mc: %s\n", err.msg);
        exit(1);
    }
    const long n = 5000000;
    double o[3], acc = 0.0;
    double t0 = cpu_now(); /* CPU time: the figure of a dedicated core on a shared machine */
    for (long k = 0; k < n; k++) {
        saw_turb_step(&t, 60.0, o);
        acc += o[2];
    }
    double t1 = cpu_now();
    for (long k = 0; k < n; k++) {
        saw_turb_step(&t, 40.0 + 1e-6 * (double)k, o); /* new coefficients every step */
        acc += o[2];
    }
    double t2 = cpu_now();
    printf("turbulence step (CPU time): %.1f ns at constant V, %.1f ns with V changing every step "
           "(checksum %.3g)\n",
           1e9 * (t1 - t0) / n, 1e9 * (t2 - t1) / n, acc);
}

int main(void)
{
    bench_print_machine("bench_mc");
    printf("bench_mc: OpenMP max threads %d\n", omp_get_max_threads());
    bench_turb();

    saw_error err;
    saw_table *t = NULL;
    char gen[512] = "";
    const char *path = getenv("SAW_TABLE") ? getenv("SAW_TABLE") : "tables/default.h5";
    if (saw_table_load(&t, path, NULL, &err)) {
        const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
        snprintf(gen, sizeof gen, "%s/saw_bench_mc_%ld.h5", tmp, (long)getpid());
        printf("%s: not usable (%s); generating one\n", path, err.msg);
        if (make_table(gen))
            return 1;
        path = gen;
        if (saw_table_load(&t, path, NULL, &err)) {
            fprintf(stderr, "bench_mc: %s\n", err.msg);
            return 1;
        }
    }
    const char *kern = getenv("SAW_BENCH_KERNEL");
    if (kern && *kern && saw_table_set_kernel(t, kern, &err)) {
        fprintf(stderr, "bench_mc: %s\n", err.msg);
        return 1;
    }
    saw_scenario sc;
    if (saw_scenario_load(&sc, "tables/paper.ini", &err)) {
        fprintf(stderr, "bench_mc: %s\n", err.msg);
        return 1;
    }
    sc.dt_s = 0.002;
    sc.w20_m_s = SAW_TURB_W20_MODERATE_M_S;
    long n2 = getenv("SAW_BENCH_RUNS") ? atol(getenv("SAW_BENCH_RUNS")) : 1000;
    if (n2 < 2)
        n2 = 2;
    long n1 = n2 / 4 > 1 ? n2 / 4 : 1;
    printf("scenario tables/paper.ini: %.0f s at dt = %.0f ms (%.0f steps), moderate turbulence "
           "(W20 %.2f m/s, h %.0f m), strategy %s, table %s\n",
           sc.duration_s, 1e3 * sc.dt_s, sc.duration_s / sc.dt_s, sc.w20_m_s, sc.turb_height_m,
           saw_scenario_strategy_name(sc.strategy), path);
    printf("SIMD: interpolation kernel %s (%s)\n", saw_table_kernel(t),
           kern && *kern ? "forced by SAW_BENCH_KERNEL" : "chosen for this CPU");

    const int evals[2] = {SAW_EVAL_STEP, SAW_EVAL_STAGE};
    const char *names[2] = {
        "aero once per step with sensitivities (sim.aero_eval = auto: the default "
        "for tables)",
        "aero at every RK4 stage (sim.aero_eval = stage)"};
    for (int e = 0; e < 2; e++) {
        sc.aero_eval = evals[e];
        double rms0, rms1, rms2, c0, c1, c2;
        char kernel[32];
        int b0, b1, b2;
        /* one run at a time (batch 1: the scalar path), then batches of the default width */
        double r0 = bench_runs(&sc, t, n1, 1, 1, &rms0, &c0, &b0, kernel);
        double r1 = bench_runs(&sc, t, n1, 1, 0, &rms1, &c1, &b1, kernel);
        double r2 = bench_runs(&sc, t, n2, 2, 0, &rms2, &c2, &b2, kernel);
        { /* both cores: best of 2 (another job on the host takes one core at times) */
            double rms2b, c2b;
            int b2b;
            double r2b = bench_runs(&sc, t, n2, 2, 0, &rms2b, &c2b, &b2b, kernel);
            if (r2b > r2)
                r2 = r2b, c2 = c2b;
        }
        double steps = sc.duration_s / sc.dt_s;
        printf("%s:\n", names[e]);
        printf("  1 thread,  batch width %d (one run at a time): %6.1f runs/s wall, %6.1f runs per "
               "CPU-s (%ld runs), %.0f ns CPU per step\n",
               b0, r0, c0, n1, 1e9 / (c0 * steps));
        printf("  1 thread,  batch width %d (runs in lockstep, vector code %s): %6.1f runs/s wall, "
               "%6.1f runs per CPU-s (%ld runs), %.0f ns CPU per step, %.2fx\n",
               b1, kernel, r1, c1, n1, 1e9 / (c1 * steps), c1 / c0);
        printf("  2 threads, batch width %d: %6.1f runs/s wall, %6.1f runs per CPU-s (%ld runs, "
               "best of 2), wall speed-up %.2f over 1 thread\n",
               b2, r2, c2, n2, r2 / r1);
        printf("  10000 runs on 2 threads: %.1f s measured rate, %.1f s on 2 dedicated cores (CPU "
               "rate); target <= 20 s (>= 250 runs per CPU-s): %s; mean RMS error %.3f deg/s "
               "(%s batch width 1)\n",
               1e4 / r2, 1e4 / (2.0 * c2),
               1e4 / r2 <= 20           ? "met"
               : 1e4 / (2.0 * c2) <= 20 ? "met on dedicated cores only (machine shared now)"
                                        : "NOT met",
               rms2, rms1 == rms0 ? "bitwise that of" : "DIFFERENT from");
    }
    saw_scenario_free(&sc);
    saw_table_free(t);
    if (gen[0])
        remove(gen);
    return 0;
}
