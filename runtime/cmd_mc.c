/*
 * cmd_mc.c -- saw-sim mc: Monte Carlo gust runs of a scenario (saw/mc.h): N runs, each
 * with its own Dryden turbulence keyed by (seed, run index) and optional log-normal
 * dispersions; per-run metrics, statistics and the p(t) envelope to an HDF5 file that is
 * identical whatever the thread count; a summary on stdout (text or --json).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "saw/cli.h"
#include "saw/io.h"
#include "saw/mc.h"
#include "saw/scenario.h"
#include "saw/sim.h"
#include "saw/table.h"
#include "saw/turb.h"

#define NAME "saw-sim mc"

static void help(FILE *f)
{
    fprintf(f,
            "usage: " NAME " --scenario S [--tables T] [--runs N] [--seed K] [--strategy NAME]\n"
            "                   [--threads N] [--turbulence LEVEL] [--cv-act-tau X] [--cv-ixx X]\n"
            "                   [--cv-ctrl X] [--cv-damp X] [--envelope N] -o FILE.h5 [--json] [--quiet]\n"
            "\n"
            "N independent closed-loop runs of the scenario, each with its own Dryden turbulence\n"
            "(Philox stream keyed by seed and run index) and optional log-normal dispersions (mean 1)\n"
            "of the actuator lag, the roll inertia and the aerodynamic control / damping moments.\n"
            "Per-run metrics (RMS and max tracking error, worst settling time, time saturated, max\n"
            "deflections, clamped lookups), their statistics (mean, std, p50, p90, p99, worst run) and\n"
            "the envelope of p(t) over the runs go to FILE.h5 (written to a temporary name, then\n"
            "renamed); the file is identical whatever the thread count. Plot: tools/plot_mc.py.\n"
            "\n"
            "options:\n"
            "  --scenario S       scenario INI file (required)\n"
            "  --tables T         table HDF5 file (required unless the scenario's sim.aero = linear)\n"
            "  --runs N           number of runs, >= 1                          [default 100]\n"
            "  --seed K           seed of the streams, integer >= 0             [default: turbulence.seed]\n"
            "  --strategy NAME    te | le | te-reversal | allocate               [default: the scenario's]\n"
            "  --threads N        OpenMP threads, >= 1                          [default: OMP default]\n"
            "  --turbulence L     none | light | moderate | severe, or W20 [m/s] [default: the scenario's]\n"
            "  --cv-act-tau X     coefficient of variation of the actuator lag  [default 0]\n"
            "  --cv-ixx X         ... of the roll inertia I_xx                  [default 0]\n"
            "  --cv-ctrl X        ... of the aerodynamic moment at p = 0        [default 0]\n"
            "  --cv-damp X        ... of the roll-damping moment                [default 0]\n"
            "                     (each in [0, 1]; 0 = no dispersion)\n"
            "  --envelope N       time samples of the stored p(t) envelope, 0 = none [default 500]\n"
            "  -o, --output F     output HDF5 file (required)\n"
            "  --json             machine-readable summary on stdout           [default: text]\n"
            "  --quiet            no progress bar                               [default: bar on a terminal]\n"
            "  --help             this text\n"
            "\n"
            "exit status: 0 ok, 1 computation failed (no run succeeded, or writing failed),\n"
            "             2 bad usage or input\n");
}

/* JSON has no infinity or NaN: both print as null (an infinite settling statistic means a
 * reference step never settled; untracked_windows counts those). */
typedef struct progress_ctx {
    double t0, last;
    int quiet;
} progress_ctx;

static void progress(long done, long total, void *ctx)
{
    progress_ctx *p = ctx;
    double now = saw_cli_now();
    if (done < total && now - p->last < 0.2)
        return;
    p->last = now;
    saw_cli_progress(done, total, p->t0, p->quiet);
}

static int usage_error(const char *msg)
{
    fprintf(stderr, NAME ": %s (see " NAME " --help)\n", msg);
    return 2;
}

int saw_sim_cmd_mc(int argc, char **argv)
{
    enum { O_CVA = 256, O_CVI, O_CVC, O_CVD, O_ENV, O_TURB, O_QUIET, O_STRAT, O_SEED, O_THR };
    static const struct option opts[] = {
        {"scenario", required_argument, NULL, 's'},
        {"tables", required_argument, NULL, 't'},
        {"runs", required_argument, NULL, 'n'},
        {"seed", required_argument, NULL, O_SEED},
        {"strategy", required_argument, NULL, O_STRAT},
        {"threads", required_argument, NULL, O_THR},
        {"turbulence", required_argument, NULL, O_TURB},
        {"cv-act-tau", required_argument, NULL, O_CVA},
        {"cv-ixx", required_argument, NULL, O_CVI},
        {"cv-ctrl", required_argument, NULL, O_CVC},
        {"cv-damp", required_argument, NULL, O_CVD},
        {"envelope", required_argument, NULL, O_ENV},
        {"output", required_argument, NULL, 'o'},
        {"json", no_argument, NULL, 'j'},
        {"quiet", no_argument, NULL, O_QUIET},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    const char *scn_path = NULL, *tab_path = NULL, *out_path = NULL,
               *turb_arg = NULL;
    int json = 0, quiet = 0, c, strategy = -1;
    double seed_d = -1;
    saw_mc_options mo;
    saw_mc_options_default(&mo);
    saw_error err;
    saw_error_clear(&err);
    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, ":o:", opts, NULL)) != -1) {
        int rc = SAW_OK, iv = 0;
        double dv = 0;
        switch (c) {
        case 's': scn_path = optarg; break;
        case 't': tab_path = optarg; break;
        case 'o': out_path = optarg; break;
        case 'j': json = 1; break;
        case O_QUIET: quiet = 1; break;
        case O_TURB: turb_arg = optarg; break;
        case O_STRAT:
            if ((strategy = saw_scenario_strategy_parse(optarg)) < 0) {
                fprintf(stderr, NAME ": --strategy: expected te, le, te-reversal or allocate, got '%s'\n", optarg);
                return 2;
            }
            break;
        case 'n':
            if ((rc = saw_cli_double("--runs", optarg, &dv, &err)) == SAW_OK &&
                !(dv >= 1 && dv <= 1e9 && dv == floor(dv)))
                rc = saw_error_set(&err, SAW_E_INVAL, "--runs: must be an integer in [1, 1e9], got '%s'", optarg);
            mo.runs = (long)dv;
            break;
        case O_SEED:
            if ((rc = saw_cli_double("--seed", optarg, &seed_d, &err)) == SAW_OK &&
                !(seed_d >= 0 && seed_d <= 9007199254740992.0 && seed_d == floor(seed_d)))
                rc = saw_error_set(&err, SAW_E_INVAL, "--seed: must be an integer in [0, 2^53], got '%s'", optarg);
            break;
        case O_THR:
            rc = saw_cli_int_range("--threads", optarg, 1, SAW_CLI_MAX_THREADS, &iv, &err);
            mo.threads = iv;
            break;
        case O_ENV:
            if ((rc = saw_cli_int("--envelope", optarg, &iv, &err)) == SAW_OK && (iv < 0 || iv > 100000))
                rc = saw_error_set(&err, SAW_E_INVAL, "--envelope: must be in [0, 100000], got %d", iv);
            mo.envelope_max = iv;
            break;
        case O_CVA: case O_CVI: case O_CVC: case O_CVD: {
            static const char *const fl[] = {"--cv-act-tau", "--cv-ixx", "--cv-ctrl", "--cv-damp"};
            int k = c - O_CVA;
            if ((rc = saw_cli_double(fl[k], optarg, &dv, &err)) == SAW_OK && !(dv >= 0 && dv <= 1))
                rc = saw_error_set(&err, SAW_E_INVAL, "%s: must be in [0, 1], got %g", fl[k], dv);
            mo.cv[k] = dv;
            break;
        }
        case 'h': help(stdout); return 0;
        case ':': {
            char m[160];
            snprintf(m, sizeof m, "%s: needs a value", argv[optind - 1]);
            return usage_error(m);
        }
        default: {
            char m[160];
            snprintf(m, sizeof m, "unknown option '%s'", argv[optind - 1]);
            return usage_error(m);
        }
        }
        if (rc != SAW_OK) {
            fprintf(stderr, NAME ": %s\n", err.msg);
            return 2;
        }
    }
    if (optind < argc) {
        char m[160];
        snprintf(m, sizeof m, "unexpected argument '%.100s'", argv[optind]);
        return usage_error(m);
    }
    if (!scn_path)
        return usage_error("--scenario: required");
    if (!out_path)
        return usage_error("-o: an output file is required");
    saw_cli_interrupt_exit(NAME, out_path);

    saw_scenario sc;
    int rc = saw_scenario_load(&sc, scn_path, &err);
    if (rc) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        return rc == SAW_E_NOMEM ? 1 : 2;
    }
    int status = 0;
    saw_table *tab = NULL;
    saw_mc_result *res = NULL;
    if (turb_arg) {
        double w20;
        saw_error e2;
        if (saw_turb_level_w20(turb_arg, &w20, &e2) != SAW_OK &&
            saw_cli_double("--turbulence", turb_arg, &w20, &e2) != SAW_OK) {
            fprintf(stderr, NAME ": --turbulence: expected none, light, moderate, severe or W20 in m/s, got '%s'\n", turb_arg);
            status = 2;
            goto done;
        }
        if (!(w20 >= 0)) {
            fprintf(stderr, NAME ": --turbulence: W20 must be >= 0 m/s, got %g\n", w20);
            status = 2;
            goto done;
        }
        sc.w20_m_s = w20;
    }
    if (sc.aero == SAW_AEROMODE_DIRECT) {
        fprintf(stderr, NAME ": %s: sim.aero = direct: Monte Carlo runs on tables (or linear); "
                        "use saw-sim validate --scenario for direct solves\n", scn_path);
        status = 2;
        goto done;
    }
    if (sc.aero == SAW_AEROMODE_TABLE) {
        if (!tab_path) {
            fprintf(stderr, NAME ": --tables: required for sim.aero = table (%s)\n", scn_path);
            status = 2;
            goto done;
        }
        if ((rc = saw_table_load(&tab, tab_path, NULL, &err))) {
            fprintf(stderr, NAME ": %s\n", err.msg);
            status = rc == SAW_E_NOMEM ? 1 : 2;
            goto done;
        }
    }
    const char *inputs[] = {scn_path, tab_path};
    if (saw_io_check_output("-o", out_path, inputs, 2, &err)) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = 2;
        goto done;
    }
    mo.seed = seed_d >= 0 ? (uint64_t)seed_d : sc.seed;
    progress_ctx pc = {saw_cli_now(), 0.0, quiet};
    mo.progress = progress;
    mo.progress_ctx = &pc;

    saw_sim_options so;
    saw_sim_options_default(&so);
    so.table = tab;
    so.strategy = strategy;
    if ((rc = saw_mc_run(&sc, &so, &mo, &res, &err))) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = rc == SAW_E_INVAL || rc == SAW_E_DOMAIN ? 2 : 1;
        goto done;
    }

    saw_mc_meta meta;
    memset(&meta, 0, sizeof meta);
    meta.scenario_path = scn_path;
    meta.scenario_text = sc.text;
    meta.table_path = tab_path;
    meta.table_sha256 = tab ? saw_table_attr(tab, "config_sha256") : NULL;
    meta.table_generator_version = tab ? saw_table_attr(tab, "generator_version") : NULL;
    meta.strategy = saw_scenario_strategy_name(strategy >= 0 ? strategy : sc.strategy);
    meta.aero = saw_scenario_aero_name(sc.aero);
    meta.seed = mo.seed;
    memcpy(meta.cv, mo.cv, sizeof meta.cv);
    meta.w20_m_s = sc.w20_m_s;
    meta.turb_height_m = sc.turb_height_m;
    meta.dt_s = sc.dt_s;
    if ((rc = saw_mc_write_h5(res, &meta, out_path, &err))) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = 1;
        goto done;
    }

    const saw_mc_info *mi = saw_mc_metric_info();
    long n_env = 0; /* ok runs past the flutter margin */
    for (long i = 0; i < res->runs; i++)
        n_env += res->status[i] == SAW_OK && res->metric[SAW_MC_ENVELOPE * res->runs + i] > 0;
    if (n_env)
        fprintf(stderr, NAME ": warning: %ld of %ld runs fly past V_F / %.3g (the flutter "
                        "margin; metric envelope_exceeded)\n",
                n_env, res->n_ok, sc.env_margin);
    if (json) {
        printf("{\"output\": ");
        saw_cli_json_str(stdout, out_path);
        printf(", \"scenario\": ");
        saw_cli_json_str(stdout, scn_path);
        printf(", \"strategy\": ");
        saw_cli_json_str(stdout, meta.strategy);
        printf(", \"runs\": %ld, \"n_ok\": %ld, \"seed\": %llu, \"threads\": %d, \"wall_s\": %.4g, "
               "\"runs_per_s\": %.4g, \"w20_m_s\": %.6g, \"v_rev_m_s\": ",
               res->runs, res->n_ok, (unsigned long long)mo.seed, res->threads, res->wall_s,
               res->wall_s > 0 ? (double)res->runs / res->wall_s : 0.0, sc.w20_m_s);
        saw_cli_json_num(stdout, res->v_rev_m_s, 10);
        printf(", \"envelope_exceeded_runs\": %ld, \"first_error\": ", n_env);
        if (res->first_error[0])
            saw_cli_json_str(stdout, res->first_error);
        else
            printf("null");
        printf(", \"metrics\": {");
        for (int k = 0; k < SAW_MC_NMETRIC; k++) {
            printf("%s\"%s\": {\"units\": \"%s\"", k ? ", " : "", mi[k].name, mi[k].units);
            for (int s = 0; s < SAW_MC_NSTAT; s++) {
                printf(", \"%s\": ", saw_mc_stat_names[s]);
                saw_cli_json_num(stdout, res->stat[k][s], 10);
            }
            printf(", \"worst_run\": %ld}", res->worst[k]);
        }
        printf("}}\n");
    } else {
        printf("%s: %ld runs (%ld ok) of %s, strategy %s, seed %llu, W20 %.3g m/s: %.2f s on %d "
               "thread(s), %.0f runs/s\n",
               out_path, res->runs, res->n_ok, scn_path, meta.strategy,
               (unsigned long long)mo.seed, sc.w20_m_s, res->wall_s, res->threads,
               res->wall_s > 0 ? (double)res->runs / res->wall_s : 0.0);
        if (res->first_error[0])
            printf("first failure: %s\n", res->first_error);
        printf("runs past the flutter margin (V_peak x %.3g > V_F): %ld of %ld\n", sc.env_margin,
               n_env, res->n_ok);
        printf("%-24s %-6s %11s %11s %11s %11s %11s %8s\n", "metric", "units", "mean", "std",
               "p50", "p90", "p99", "worst");
        for (int k = 0; k < SAW_MC_NMETRIC; k++)
            printf("%-24s %-6s %11.4g %11.4g %11.4g %11.4g %11.4g %8ld\n", mi[k].name,
                   mi[k].units, res->stat[k][SAW_MC_MEAN], res->stat[k][SAW_MC_STD],
                   res->stat[k][SAW_MC_P50], res->stat[k][SAW_MC_P90], res->stat[k][SAW_MC_P99],
                   res->worst[k]);
    }
    if (res->n_ok == 0) {
        fprintf(stderr, NAME ": no run succeeded (%s)\n", res->first_error);
        status = 1;
    }

done:
    saw_mc_result_free(res);
    saw_table_free(tab);
    saw_scenario_free(&sc);
    return status;
}
