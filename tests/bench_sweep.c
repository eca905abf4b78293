/* bench_sweep.c -- the default grid (tables/default.ini) swept with 1 and 2 threads: points,
 * wall time, points per second, the 2-thread speedup, and the fraction of time in each
 * stage (model, section factoring, Newton solves, HDF5 write). Targets (README, Performance): the
 * default grid in under 30 s with 2 threads, a 2-thread speedup of at least 1.8. Also the
 * per-pair variant (no shared prepare stage: each thread factors the pairs it sweeps) for
 * comparison, the mean Newton iterations with and without warm starts, and the 2-thread
 * sweep with the vortex-lattice loads against strip theory (target: at most 2x). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_env.h"
#include "saw/cli.h"
#include "saw/config.h"
#include "saw/sweep.h"

typedef struct figures {
    double wall_s, solve_s, write_s, stage[SAW_SWEEP_NSTAGES];
    double section_s, assembly_s, factor_s; /* summed over threads */
    double mean_iter;
    double flutter_s; /* [s] wall after the solve stage, before the write (the flutter analysis
                       * is a task of the solve stage: what is left here is its tail) */
    double cpu_s;     /* [s] process CPU time of the run (all threads) */
    long points, bad;
} figures;

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int sweep(const saw_wing *w, int threads, int warm, int shared, int write, figures *f)
{
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    o.threads = threads;
    o.warm_start = warm;
    o.shared_prepare = shared;
    o.timing = 1;
    saw_sweep_result r;
    saw_error e;
    double c0 = cpu_now();
    if (saw_sweep_run(w, &o, &r, &e) != SAW_OK) {
        fprintf(stderr, "bench_sweep: %s\n", e.msg);
        return 1;
    }
    if (write) {
        char path[256];
        snprintf(path, sizeof path, "build/bench_sweep.%ld.h5", (long)getpid());
        if (saw_sweep_write_result(path, w, &r, NULL, &e) != SAW_OK) {
            fprintf(stderr, "bench_sweep: %s\n", e.msg);
            saw_sweep_result_free(&r);
            return 1;
        }
        remove(path);
    }
    double c1 = cpu_now();
    memset(f, 0, sizeof *f);
    f->cpu_s = c1 - c0;
    for (int s = 0; s < SAW_SWEEP_NSTAGES; s++)
        f->stage[s] = r.stage_s[s];
    f->wall_s = r.wall_time_s + r.stage_s[SAW_SWEEP_STAGE_WRITE];
    f->flutter_s = r.wall_time_s - r.stage_s[SAW_SWEEP_STAGE_MODEL] -
                   r.stage_s[SAW_SWEEP_STAGE_PREPARE] - r.stage_s[SAW_SWEEP_STAGE_SOLVE];
    f->section_s = r.aero.section_s;
    f->assembly_s = r.aero.assembly_s;
    f->factor_s = r.aero.factor_s;
    f->points = r.n_points;
    f->bad = r.n_points - r.count[SAW_AERO_CONVERGED];
    double it = 0;
    for (long i = 0; i < r.n_points; i++)
        it += r.iterations[i];
    f->mean_iter = it / (double)r.n_points;
    saw_sweep_result_free(&r);
    return 0;
}

static void print(const char *label, const figures *f)
{
    double w = f->wall_s;
    printf("%-28s %7ld points  %7.2f s  %8.0f points/s  (model %4.1f%%, sections+prepare "
           "%4.1f%%, solve %4.1f%%, after-solve %4.1f%%, write %4.1f%%); CPU %.2f s\n",
           label, f->points, w, (double)f->points / w, 100 * f->stage[SAW_SWEEP_STAGE_MODEL] / w,
           100 * f->stage[SAW_SWEEP_STAGE_PREPARE] / w, 100 * f->stage[SAW_SWEEP_STAGE_SOLVE] / w,
           100 * f->flutter_s / w, 100 * f->stage[SAW_SWEEP_STAGE_WRITE] / w, f->cpu_s);
}

/* CPU time over wall time: ~threads when the cores were ours, less when shared. */
static double busy(const figures *f)
{
    return f->cpu_s / f->wall_s;
}

int main(void)
{
    bench_print_machine("bench_sweep");
    printf("SIMD: generator compiled for the baseline ISA (x86-64: sse2; no run-time kernel "
           "choice), %s; 2-thread figures best of 2\n",
           bench_blas_core());
    saw_wing w;
    saw_error e;
    if (saw_config_load(&w, "tables/default.ini", &e) != SAW_OK) {
        fprintf(stderr, "bench_sweep: %s\n", e.msg);
        return 1;
    }
    printf("grid: tef %s (%d), lef %s (%d), alpha %s (%d), V %s (%d)\n", w.tef_deg.spec,
           w.tef_deg.n, w.lef_deg.spec, w.lef_deg.n, w.alpha_deg.spec, w.alpha_deg.n,
           w.speed_m_s.spec, w.speed_m_s.n);
    figures f1, f2, f2b, fs1, fs2, fc;
    if (sweep(&w, 1, 1, 1, 1, &f1) || sweep(&w, 2, 1, 1, 1, &f2) || sweep(&w, 2, 1, 1, 1, &f2b) ||
        sweep(&w, 1, 1, 0, 0, &fs1) || sweep(&w, 2, 1, 0, 0, &fs2) || sweep(&w, 2, 0, 1, 0, &fc))
        return 1;
    if (f2b.wall_s < f2.wall_s)
        f2 = f2b;
    print("1 thread", &f1);
    print("2 threads", &f2);
    printf(
        "speedup with 2 threads: %.2f (target >= 1.8); 2-thread wall %.2f s (target <= 1.0 s), "
        "1 thread %.2f s; of it after the solve stage %.3f s (the flutter analysis is one of its "
        "tasks)\n",
        f1.wall_s / f2.wall_s, f2.wall_s, f1.wall_s, f2.flutter_s);
    printf("cores busy (CPU time / wall): %.2f with 1 thread, %.2f with 2; CPU-time ratio "
           "2-thread/1-thread %.2f (1.0 = no parallel overhead)\n",
           busy(&f1), busy(&f2), f2.cpu_s / f1.cpu_s);
    double cpu = f1.section_s + f1.assembly_s + f1.factor_s;
    printf("inside the 1-thread solves (aero timing): section loads %.1f%%, assembly %.1f%%, "
           "LU factor/solve %.1f%% of %.2f s timed\n",
           100 * f1.section_s / cpu, 100 * f1.assembly_s / cpu, 100 * f1.factor_s / cpu, cpu);
    print("per-pair factoring, 1 thread", &fs1);
    print("per-pair factoring, 2 thr.", &fs2);
    printf("per-pair factoring speedup: %.2f\n", fs1.wall_s / fs2.wall_s);
    printf("mean Newton iterations: %.2f warm-started along speed, %.2f cold (2-thread wall "
           "%.2f s cold)\n",
           f2.mean_iter, fc.mean_iter, fc.wall_s);
    printf("points not converged / diverged / stalled: %ld\n", f2.bad);
    /* the same grid with the vortex-lattice wing loads (docs/theory.md §3.1) */
    w.aero_model = SAW_AERO_MODEL_VLM;
    figures v2, v2b;
    if (sweep(&w, 2, 1, 1, 1, &v2) || sweep(&w, 2, 1, 1, 1, &v2b))
        return 1;
    if (v2b.wall_s < v2.wall_s)
        v2 = v2b;
    print("vlm, 2 threads", &v2);
    printf("vlm / strip, 2 threads: wall %.2f, CPU %.2f (target <= 2.0); vlm mean Newton "
           "iterations %.2f; not converged / diverged / stalled: %ld\n",
           v2.wall_s / f2.wall_s, v2.cpu_s / f2.cpu_s, v2.mean_iter, v2.bad);
    saw_config_free(&w);
    return 0;
}
