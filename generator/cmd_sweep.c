/*
 * cmd_sweep.c -- saw-gen sweep: solve the static aeroelastic problem over the config's
 * [grid] (TEF x LEF x alpha x V, OpenMP) and write the HDF5 table.
 *
 * Ctrl-C / SIGTERM: the handler only sets a flag (the program's, not the library's); the
 * sweep polls it, stops, and nothing is written, so an earlier file at the target is left
 * as it was. A second signal kills the process at once (SA_RESETHAND); no temporary exists
 * outside the brief write stage, and the writer removes its own on any failure.
 */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd.h"
#include "saw/cli.h"
#include "saw/config.h"
#include "saw/io.h"
#include "saw/sweep.h"

static volatile sig_atomic_t stop_flag; /* set by the signal handler, polled by the sweep */

static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: saw-gen sweep [--config FILE] -o FILE.h5 [--threads N] [--quiet] [--json]\n"
            "\n"
            "Solve the nonlinear static aeroelastic problem at every point of the config's\n"
            "[grid] (tef_deg x lef_deg x alpha_deg x speed_m_s) and write the HDF5 table\n"
            "(schema: docs/tables.md). Points that do not converge, diverge or stall are\n"
            "recorded in the 'status' dataset with NaN values and counted in the summary.\n"
            "\n"
            "  -c, --config FILE    wing configuration (default tables/default.ini)\n"
            "  -o, --output FILE    table to write (required); written to a temporary in the\n"
            "                       same folder and renamed into place when complete\n"
            "  -t, --threads N      OpenMP threads (default: OMP_NUM_THREADS or all cores);\n"
            "                       values are bit-identical for any N\n"
            "      --no-warm-start  solve every point from the undeformed state (default: warm\n"
            "                       start from the previous speed of the same (tef, lef, alpha))\n"
            "  -q, --quiet          no progress bar (it is shown only on a terminal anyway)\n"
            "      --json           print the summary as one JSON object on stdout\n"
            "  -h, --help           this help\n"
            "\n"
            "Exit status: 0 written, 1 the sweep failed or was interrupted (nothing written),\n"
            "2 bad usage or config.\n");
}

typedef struct progress_ctx {
    double t0;    /* [s] start (saw_cli_now) */
    double last;  /* [s] time of the last redraw */
    int quiet;
} progress_ctx;

static void progress(long done, long total, void *ctx)
{
    progress_ctx *p = ctx;
    double now = saw_cli_now();
    if (done < total && now - p->last < 0.1)
        return; /* redraw at most ten times a second */
    p->last = now;
    saw_cli_progress(done, total, p->t0, p->quiet);
}

int saw_gen_cmd_sweep(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"config", required_argument, NULL, 'c'}, {"output", required_argument, NULL, 'o'},
        {"threads", required_argument, NULL, 't'}, {"quiet", no_argument, NULL, 'q'},
        {"json", no_argument, NULL, 'j'},         {"no-warm-start", no_argument, NULL, 'w'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    const char *config = "tables/default.ini", *out = NULL;
    int threads = 0, quiet = 0, json = 0, warm = 1;
    saw_error err;
    saw_error_clear(&err);
    optind = 1;
    int ch;
    while ((ch = getopt_long(argc, argv, "c:o:t:qh", longopts, NULL)) != -1) {
        switch (ch) {
        case 'c':
            config = optarg;
            break;
        case 'o':
            out = optarg;
            break;
        case 't':
            if (saw_cli_int_range("--threads", optarg, 1, SAW_CLI_MAX_THREADS, &threads, &err)) {
                fprintf(stderr, "saw-gen sweep: %s\n", err.msg);
                return 2;
            }
            break;
        case 'q':
            quiet = 1;
            break;
        case 'j':
            json = 1;
            break;
        case 'w':
            warm = 0;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            fprintf(stderr, "saw-gen sweep: bad option (try saw-gen sweep --help)\n");
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "saw-gen sweep: unexpected argument '%s' (try --help)\n", argv[optind]);
        return 2;
    }
    if (!out) {
        fprintf(stderr, "saw-gen sweep: -o FILE.h5 is required (try --help)\n");
        return 2;
    }
    /* Refuse an unwritable target folder now, not after the whole sweep. */
    {
        char folder[1024];
        snprintf(folder, sizeof folder, "%s", out);
        char *slash = strrchr(folder, '/');
        if (slash)
            slash[slash == folder ? 1 : 0] = '\0';
        else
            snprintf(folder, sizeof folder, ".");
        if (access(folder, W_OK) != 0) {
            fprintf(stderr, "saw-gen sweep: %s: target folder '%s' is not writable\n", out,
                    folder);
            return 2;
        }
    }

    saw_wing wing;
    if (saw_config_load(&wing, config, &err) != SAW_OK) {
        fprintf(stderr, "saw-gen sweep: %s\n", err.msg);
        return 2;
    }
    const char *inputs[] = {config, wing.airfoil};
    if (saw_io_check_output("-o", out, inputs, 2, &err) != SAW_OK) {
        fprintf(stderr, "saw-gen sweep: %s\n", err.msg);
        saw_config_free(&wing);
        return 2;
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    struct sigaction old_int, old_term;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    stop_flag = 0;

    progress_ctx pc = {saw_cli_now(), 0.0, quiet};
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    o.threads = threads;
    o.warm_start = warm;
    o.stop = &stop_flag;
    o.progress = quiet ? NULL : progress;
    o.progress_ctx = &pc;
    saw_sweep_result res;
    int rc = saw_sweep_run(&wing, &o, &res, &err);
    if (rc == SAW_OK)
        rc = saw_sweep_write_result(out, &wing, &res, &stop_flag, &err);
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    if (rc != SAW_OK) {
        if (rc == SAW_E_INTR)
            fprintf(stderr, "saw-gen sweep: interrupted; %s not written (an earlier file is "
                            "left untouched)\n", out);
        else
            fprintf(stderr, "saw-gen sweep: %s\n", err.msg);
        saw_sweep_result_free(&res);
        saw_config_free(&wing);
        return rc == SAW_E_INVAL ? 2 : 1; /* a grid or constants the table cannot hold */
    }

    double wall = res.wall_time_s + res.stage_s[SAW_SWEEP_STAGE_WRITE];
    long bad = res.n_points - res.count[SAW_AERO_CONVERGED];
    if (json) {
        printf("{\"output\": ");
        saw_cli_json_str(stdout, out);
        printf(", \"config\": ");
        saw_cli_json_str(stdout, config);
        printf(", \"config_sha256\": \"%s\", \"points\": %ld, \"converged\": %ld, "
               "\"not_converged\": %ld, \"diverged\": %ld, \"stalled\": %ld, \"threads\": %d, "
               "\"wall_time_s\": %.6g, \"points_per_s\": %.6g, \"stage_s\": {\"model\": %.6g, "
               "\"prepare\": %.6g, \"solve\": %.6g, \"write\": %.6g}}\n",
               res.config_sha256, res.n_points, res.count[SAW_AERO_CONVERGED],
               res.count[SAW_AERO_NOT_CONVERGED], res.count[SAW_AERO_DIVERGED],
               res.count[SAW_AERO_STALLED], res.threads, wall,
               wall > 0 ? (double)res.n_points / wall : 0.0, res.stage_s[SAW_SWEEP_STAGE_MODEL],
               res.stage_s[SAW_SWEEP_STAGE_PREPARE], res.stage_s[SAW_SWEEP_STAGE_SOLVE],
               res.stage_s[SAW_SWEEP_STAGE_WRITE]);
    } else {
        printf("saw-gen sweep: %s: %ld points (%ld converged, %ld not converged, %ld diverged, "
               "%ld stalled%s) in %.2f s on %d thread%s (%.0f points/s)\n",
               out, res.n_points, res.count[SAW_AERO_CONVERGED],
               res.count[SAW_AERO_NOT_CONVERGED], res.count[SAW_AERO_DIVERGED],
               res.count[SAW_AERO_STALLED], bad ? "; their values are NaN" : "", wall,
               res.threads, res.threads == 1 ? "" : "s",
               wall > 0 ? (double)res.n_points / wall : 0.0);
    }
    saw_sweep_result_free(&res);
    saw_config_free(&wing);
    return 0;
}
