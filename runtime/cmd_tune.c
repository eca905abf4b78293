/*
 * cmd_tune.c -- saw-sim tune: the paper's controller design step (Simulink Response
 * Optimization) on the table runtime: Nelder-Mead over the PID gains and the
 * dynamic-pressure schedule exponent of a scenario, minimising the tracking error with
 * penalties for the scenario's requirements (saw/tune.h); reports the cost and every
 * requirement before and after, and writes the scenario with the tuned gains (atomically).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "saw/cli.h"
#include "saw/io.h"
#include "saw/scenario.h"
#include "saw/table.h"
#include "saw/tune.h"
#include "saw/turb.h"

#define NAME "saw-sim tune"
#define MAX_SPEEDS 256

static void help(FILE *f)
{
    fprintf(f,
            "usage: " NAME " --tables T --scenario S [--strategy NAME] [--speeds LIST] [--seeds N]\n"
            "                     [options] -o TUNED.ini [--json]\n"
            "\n"
            "Tunes the PID of scenario S on the table runtime, as the paper did with Simulink\n"
            "Response Optimization: Nelder-Mead in log-gain space (restarted once from the best\n"
            "vertex; deterministic) over kp_per_s, ki_per_s2, kd, tau_d_s (if the scenario declares\n"
            "it) and the q-schedule exponent schedule_k (te and le only: the other strategies read\n"
            "the tables' effectiveness). Cost: the integrated squared tracking error of each\n"
            "case, over the ISE of a step error held for the settling time, plus penalties for the\n"
            "scenario's [requirements] (settling_time_s with band, overshoot, deflection_max_deg)\n"
            "and the time saturated (saw/tune.h). Cases: the scenario's own speed schedule, or with\n"
            "--speeds one constant-speed copy per speed; each for --seeds turbulence runs (robust\n"
            "tuning, fixed seeds). Reports cost and requirements before and after; writes S's text\n"
            "with the tuned [controller] keys (and [sim] strategy if --strategy) to TUNED.ini.\n"
            "\n"
            "options:\n"
            "  -t, --tables T       table HDF5 file (required unless the scenario's sim.aero = linear)\n"
            "  -s, --scenario S     scenario INI file (required; docs/scenario.md)\n"
            "      --strategy NAME  te | le | te-reversal | allocate          [default: the scenario's]\n"
            "      --speeds LIST    [m/s] constant-speed cases: v1,v2,... or start:step:stop\n"
            "                                                  [default: the scenario's schedule]\n"
            "      --seeds N        turbulence runs per case (run index 0..N-1), >= 1   [default 1]\n"
            "      --seed K         turbulence seed, integer >= 0    [default: turbulence.seed]\n"
            "      --turbulence L   none | light | moderate | severe, or W20 [m/s] of the cases\n"
            "                                                          [default: the scenario's]\n"
            "      --params LIST    which may be searched: kp,ki,kd,tau_d,k      [default: all]\n"
            "      --max-evals N    closed-loop evaluations of the search, >= 8   [default 400]\n"
            "      --margin X       [-] penalties start X below each requirement, in [0, 1)\n"
            "                                                                 [default 0.05]\n"
            "      --threads N      OpenMP threads over the cases, >= 1  [default: OMP default]\n"
            "  -o, --output F       tuned scenario INI (required; written atomically)\n"
            "      --json           report as one JSON object on stdout       [default: text]\n"
            "      --quiet          no progress bar                  [default: bar on a terminal]\n"
            "  -h, --help           this text\n"
            "\n"
            "exit status: 0 tuned and written (requirements met or not: see the report),\n"
            "             1 computation failed (a refused lookup, writing failed), 2 bad usage or input\n");
}

static int usage_error(const char *msg)
{
    fprintf(stderr, NAME ": %s (see " NAME " --help)\n", msg);
    return 2;
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.10g", v);
    else if (isinf(v) && v > 0)
        fputs("\"inf\"", f); /* JSON has no infinity: a settling time that never came */
    else
        fputs("null", f);
}

/* "v1,v2,..." or "start:step:stop" (stop included to 1e-9 of the step). */
static int parse_speeds(const char *s, double *v, int *n, saw_error *err)
{
    *n = 0;
    if (strchr(s, ':')) {
        double a, h, b;
        char extra;
        if (sscanf(s, "%lf:%lf:%lf%c", &a, &h, &b, &extra) != 3 || !(h > 0) || !(b >= a) ||
            !isfinite(a) || !isfinite(b))
            return saw_error_set(err, SAW_E_INVAL, "--speeds: expected start:step:stop with "
                                 "step > 0 and stop >= start, got '%s'", s);
        double m = floor((b - a) / h + 1e-9);
        if (m + 1 > MAX_SPEEDS)
            return saw_error_set(err, SAW_E_INVAL, "--speeds: at most %d speeds, got '%s'",
                                 MAX_SPEEDS, s);
        for (int i = 0; i <= (int)m; i++)
            v[(*n)++] = a + i * h;
    } else {
        char buf[4096];
        if (strlen(s) >= sizeof buf)
            return saw_error_set(err, SAW_E_INVAL, "--speeds: list too long");
        strcpy(buf, s);
        char *save = NULL;
        for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            if (*n == MAX_SPEEDS)
                return saw_error_set(err, SAW_E_INVAL, "--speeds: at most %d speeds", MAX_SPEEDS);
            int rc = saw_cli_double("--speeds", tok, &v[*n], err);
            if (rc)
                return rc;
            (*n)++;
        }
    }
    if (*n == 0)
        return saw_error_set(err, SAW_E_INVAL, "--speeds: no speed in '%s'", s);
    for (int i = 0; i < *n; i++)
        if (!(v[i] > 0))
            return saw_error_set(err, SAW_E_INVAL, "--speeds: speeds must be > 0 m/s, got %g",
                                 v[i]);
    return SAW_OK;
}

/* "kp,ki,kd,tau_d,k" -> bit mask. */
static int parse_params(const char *s, unsigned *mask, saw_error *err)
{
    static const char *const short_names[SAW_TUNE_NPAR] = {"kp", "ki", "kd", "tau_d", "k"};
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return saw_error_set(err, SAW_E_INVAL, "--params: list too long");
    strcpy(buf, s);
    *mask = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int k = -1;
        for (int i = 0; i < SAW_TUNE_NPAR; i++)
            if (!strcmp(tok, short_names[i]) || !strcmp(tok, saw_tune_param_names[i]))
                k = i;
        if (k < 0)
            return saw_error_set(err, SAW_E_INVAL, "--params: expected kp, ki, kd, tau_d or k, "
                                 "got '%s'", tok);
        *mask |= 1u << k;
    }
    if (!*mask)
        return saw_error_set(err, SAW_E_INVAL, "--params: empty list");
    return SAW_OK;
}

typedef struct progress_ctx {
    double t0, last;
    int quiet;
    int ended;      /* the bar printed its last line */
} progress_ctx;

static void progress(int evals, int max_evals, double best, void *ctx)
{
    (void)best;
    progress_ctx *p = ctx;
    double now = saw_cli_now();
    if (evals < max_evals && now - p->last < 0.2)
        return;
    p->last = now;
    saw_cli_progress(evals, max_evals, p->t0, p->quiet);
    p->ended = evals >= max_evals;
}

static void print_eval_text(const char *label, const saw_tune_eval *e)
{
    printf("%-7s cost %.6g = tracking %.6g + penalties %.6g; ISE %.6g (deg/s)^2 s over %d case(s)%s\n",
           label, e->cost, e->ise_term, e->penalty, e->ise_deg2_s, e->n_cases,
           e->diverged ? " -- DIVERGED" : "");
}

static void print_req_row(const char *label, const saw_tune_eval *e, int k)
{
    char buf[96];
    switch (k) {
    case SAW_TUNE_REQ_SETTLE:
        if (isfinite(e->settle_worst_s))
            snprintf(buf, sizeof buf, "%d/%d windows, worst %.3f s", e->n_tracked, e->n_windows,
                     e->settle_worst_s);
        else
            snprintf(buf, sizeof buf, "%d/%d windows, worst never", e->n_tracked, e->n_windows);
        break;
    case SAW_TUNE_REQ_OVERSHOOT:
        snprintf(buf, sizeof buf, "%.4f of the step", e->overshoot);
        break;
    default:
        snprintf(buf, sizeof buf, "%.3f deg", e->defl_max_deg);
        break;
    }
    printf("  %-7s %-34s %s\n", label, buf, e->met[k] ? "met" : "MISSED");
}

static void json_eval(FILE *f, const saw_tune_eval *e)
{
    fprintf(f, "{\"cost\": ");
    json_num(f, e->cost);
    fprintf(f, ", \"tracking\": ");
    json_num(f, e->ise_term);
    fprintf(f, ", \"penalties\": ");
    json_num(f, e->penalty);
    fprintf(f, ", \"ise_deg2_s\": ");
    json_num(f, e->ise_deg2_s);
    fprintf(f, ", \"cases\": %d, \"windows\": %d, \"tracked\": %d, \"excused\": %d, "
               "\"settle_worst_s\": ",
            e->n_cases, e->n_windows, e->n_tracked, e->n_excused);
    json_num(f, e->settle_worst_s);
    fprintf(f, ", \"settle_ratio\": ");
    json_num(f, e->settle_ratio);
    fprintf(f, ", \"overshoot\": ");
    json_num(f, e->overshoot);
    fprintf(f, ", \"deflection_max_deg\": ");
    json_num(f, e->defl_max_deg);
    fprintf(f, ", \"saturated_s\": ");
    json_num(f, e->saturated_s);
    fprintf(f, ", \"clamped\": %llu, \"diverged\": %d, \"requirements\": {",
            (unsigned long long)e->clamped, e->diverged);
    for (int k = 0; k < SAW_TUNE_NREQ; k++) {
        fprintf(f, "%s\"%s\": {\"limit\": ", k ? ", " : "", saw_tune_req_names[k]);
        json_num(f, e->limit[k]);
        fprintf(f, ", \"value\": ");
        json_num(f, e->value[k]);
        fprintf(f, ", \"met\": %s}", e->met[k] ? "true" : "false");
    }
    int all = 1;
    for (int k = 0; k < SAW_TUNE_NREQ; k++)
        all &= e->met[k];
    fprintf(f, "}, \"all_met\": %s}", all ? "true" : "false");
}

/* The flutter envelope (docs/scenario.md [envelope]): tuning flies the scenario's schedule
 * or the given constant speeds; past V_F / margin it warns here (mode = strict is refused
 * by every case's simulation). */
static void envelope_warning(const saw_scenario *sc, const saw_table *tab, const double *speeds,
                             int n_speeds)
{
    double vf = !isnan(sc->env_flutter_m_s) ? sc->env_flutter_m_s
                : tab                       ? saw_table_attr_num(tab, "flutter_speed_m_s")
                                            : NAN;
    double vmin, vmax;
    saw_scenario_speed_range(sc, &vmin, &vmax);
    if (speeds) {
        vmax = 0;
        for (int i = 0; i < n_speeds; i++)
            vmax = fmax(vmax, speeds[i]);
    }
    if (vf > 0 && !isinf(vf) && vmax * sc->env_margin > vf)
        fprintf(stderr, NAME ": warning: %s: the cases fly up to %.2f m/s = %.3f V_F (V_F %.2f "
                        "m/s); the flutter margin %.3g is not met\n",
                sc->path, vmax, vmax / vf, vf, sc->env_margin);
}

int saw_sim_cmd_tune(int argc, char **argv)
{
    enum { O_STRAT = 256, O_SPEEDS, O_SEEDS, O_SEED, O_TURB, O_PARAMS, O_EVALS, O_MARGIN,
           O_THR, O_QUIET };
    static const struct option opts[] = {
        {"tables", required_argument, NULL, 't'},
        {"scenario", required_argument, NULL, 's'},
        {"strategy", required_argument, NULL, O_STRAT},
        {"speeds", required_argument, NULL, O_SPEEDS},
        {"seeds", required_argument, NULL, O_SEEDS},
        {"seed", required_argument, NULL, O_SEED},
        {"turbulence", required_argument, NULL, O_TURB},
        {"params", required_argument, NULL, O_PARAMS},
        {"max-evals", required_argument, NULL, O_EVALS},
        {"margin", required_argument, NULL, O_MARGIN},
        {"threads", required_argument, NULL, O_THR},
        {"output", required_argument, NULL, 'o'},
        {"json", no_argument, NULL, 'j'},
        {"quiet", no_argument, NULL, O_QUIET},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    const char *scn_path = NULL, *tab_path = NULL, *out_path = NULL, *turb_arg = NULL,
               *speeds_arg = NULL;
    int json = 0, quiet = 0, c, n_speeds = 0;
    double speeds[MAX_SPEEDS], seed_d = -1;
    saw_tune_options to;
    saw_tune_options_default(&to);
    saw_error err;
    saw_error_clear(&err);
    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, ":t:s:o:h", opts, NULL)) != -1) {
        int rc = SAW_OK, iv = 0;
        double dv = 0;
        switch (c) {
        case 't': tab_path = optarg; break;
        case 's': scn_path = optarg; break;
        case 'o': out_path = optarg; break;
        case 'j': json = 1; break;
        case O_QUIET: quiet = 1; break;
        case O_TURB: turb_arg = optarg; break;
        case O_STRAT:
            if ((to.strategy = saw_scenario_strategy_parse(optarg)) < 0)
                rc = saw_error_set(&err, SAW_E_INVAL, "--strategy: expected te, le, te-reversal "
                                   "or allocate, got '%s'", optarg);
            break;
        case O_SPEEDS:
            speeds_arg = optarg;
            rc = parse_speeds(optarg, speeds, &n_speeds, &err);
            break;
        case O_SEEDS:
            if ((rc = saw_cli_int("--seeds", optarg, &iv, &err)) == SAW_OK &&
                !(iv >= 1 && iv <= SAW_TUNE_MAX_CASES))
                rc = saw_error_set(&err, SAW_E_INVAL, "--seeds: must be in [1, %d], got %d",
                                   SAW_TUNE_MAX_CASES, iv);
            to.n_seeds = iv;
            break;
        case O_SEED:
            if ((rc = saw_cli_double("--seed", optarg, &seed_d, &err)) == SAW_OK &&
                !(seed_d >= 0 && seed_d <= 9007199254740992.0 && seed_d == floor(seed_d)))
                rc = saw_error_set(&err, SAW_E_INVAL, "--seed: must be an integer in [0, 2^53], "
                                   "got '%s'", optarg);
            break;
        case O_PARAMS: rc = parse_params(optarg, &to.params, &err); break;
        case O_EVALS:
            if ((rc = saw_cli_int("--max-evals", optarg, &iv, &err)) == SAW_OK &&
                !(iv >= 8 && iv <= 1000000))
                rc = saw_error_set(&err, SAW_E_INVAL, "--max-evals: must be in [8, 1e6], got %d", iv);
            to.nm.max_evals = iv;
            break;
        case O_MARGIN:
            if ((rc = saw_cli_double("--margin", optarg, &dv, &err)) == SAW_OK &&
                !(dv >= 0 && dv < 1))
                rc = saw_error_set(&err, SAW_E_INVAL, "--margin: must be in [0, 1), got %g", dv);
            to.margin = dv;
            break;
        case O_THR:
            rc = saw_cli_int_range("--threads", optarg, 1, SAW_CLI_MAX_THREADS, &iv, &err);
            to.threads = iv;
            break;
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
    if (speeds_arg) {
        to.speeds = speeds;
        to.n_speeds = n_speeds;
    }

    saw_scenario sc;
    int rc = saw_scenario_load(&sc, scn_path, &err);
    if (rc) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        return rc == SAW_E_NOMEM ? 1 : 2;
    }
    int status = 0;
    saw_table *tab = NULL;
    saw_tune_result res;
    memset(&res, 0, sizeof res);
    if (turb_arg) {
        double w20;
        saw_error e2;
        if (saw_turb_level_w20(turb_arg, &w20, &e2) != SAW_OK &&
            saw_cli_double("--turbulence", turb_arg, &w20, &e2) != SAW_OK) {
            fprintf(stderr, NAME ": --turbulence: expected none, light, moderate, severe or W20 "
                            "in m/s, got '%s'\n", turb_arg);
            status = 2;
            goto done;
        }
        if (!(w20 >= 0)) {
            fprintf(stderr, NAME ": --turbulence: W20 must be >= 0 m/s, got %g\n", w20);
            status = 2;
            goto done;
        }
        to.w20_m_s = w20;
    }
    double w20_eff = isnan(to.w20_m_s) ? sc.w20_m_s : to.w20_m_s;
    if (to.n_seeds > 1 && !(w20_eff > 0)) {
        fprintf(stderr, NAME ": --seeds %d: the cases have no Dryden turbulence (%s: turbulence."
                        "intensity = none); give --turbulence or use --seeds 1\n",
                to.n_seeds, scn_path);
        status = 2;
        goto done;
    }
    to.seed = seed_d >= 0 ? (uint64_t)seed_d : sc.seed;
    if (sc.aero == SAW_AEROMODE_DIRECT) {
        fprintf(stderr, NAME ": %s: sim.aero = direct: tuning runs on the tables (aero = table) "
                        "or on eq. (7) (aero = linear)\n", scn_path);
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
    if (out_path && saw_io_check_output("-o", out_path, inputs, 2, &err)) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = 2;
        goto done;
    }
    envelope_warning(&sc, tab, to.speeds, to.n_speeds);
    progress_ctx pc = {saw_cli_now(), 0.0, quiet || json, 0};
    to.progress = progress;
    to.progress_ctx = &pc;

    if ((rc = saw_tune_run(&sc, tab, &to, &res, &err))) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = rc == SAW_E_INVAL ? 2 : 1;
        goto done;
    }
    if (!pc.ended) /* converged before the budget: close the bar */
        saw_cli_progress(to.nm.max_evals, to.nm.max_evals, pc.t0, pc.quiet);
    saw_io_out out;
    if ((rc = saw_io_out_begin(&out, out_path, 1, &err))) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = 2;
        goto done;
    }
    fputs(res.text, out.fp);
    if ((rc = saw_io_out_commit(&out, &err))) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        status = 1;
        goto done;
    }

    const char *strat = saw_scenario_strategy_name(res.strategy);
    if (json) {
        printf("{\"output\": ");
        saw_cli_json_str(stdout, out_path);
        printf(", \"scenario\": ");
        saw_cli_json_str(stdout, scn_path);
        printf(", \"tables\": ");
        if (tab_path)
            saw_cli_json_str(stdout, tab_path);
        else
            printf("null");
        printf(", \"strategy\": ");
        saw_cli_json_str(stdout, strat);
        printf(", \"speeds_m_s\": ");
        if (to.speeds) {
            printf("[");
            for (int i = 0; i < to.n_speeds; i++) {
                printf(i ? ", " : "");
                json_num(stdout, to.speeds[i]);
            }
            printf("]");
        } else
            printf("\"schedule\"");
        printf(", \"seeds\": %d, \"seed\": %llu, \"w20_m_s\": ", to.n_seeds,
               (unsigned long long)to.seed);
        json_num(stdout, w20_eff);
        printf(", \"v_rev_m_s\": ");
        json_num(stdout, res.v_rev_m_s);
        printf(", \"evals\": %d, \"max_evals\": %d, \"passes\": %d, \"converged\": %s, "
               "\"threads\": %d, \"wall_s\": %.4g, \"params\": {",
               res.nm.evals, to.nm.max_evals, res.nm.passes, res.nm.converged ? "true" : "false",
               res.threads, res.wall_s);
        for (int p = 0; p < SAW_TUNE_NPAR; p++) {
            printf("%s\"%s\": {\"start\": ", p ? ", " : "", saw_tune_param_names[p]);
            json_num(stdout, res.start.v[p]);
            printf(", \"tuned\": ");
            json_num(stdout, res.tuned.v[p]);
            printf(", \"searched\": %s, \"held\": ", (res.searched >> p) & 1 ? "true" : "false");
            if (res.held_why[p])
                saw_cli_json_str(stdout, res.held_why[p]);
            else
                printf("null");
            printf("}");
        }
        printf("}, \"before\": ");
        json_eval(stdout, &res.before);
        printf(", \"after\": ");
        json_eval(stdout, &res.after);
        printf("}\n");
    } else {
        printf("%s: strategy %s, %d case(s) (%s x %d seed(s)), %d evaluations in %d pass(es)%s, "
               "%.1f s on %d thread(s) -> %s\n",
               scn_path, strat, res.after.n_cases, to.speeds ? "constant speeds" : "schedule",
               to.n_seeds, res.nm.evals, res.nm.passes,
               res.nm.converged ? ", converged" : ", budget spent", res.wall_s, res.threads,
               out_path);
        if (!isnan(res.v_rev_m_s))
            printf("TE reversal speed (trim curve): %.2f m/s\n", res.v_rev_m_s);
        printf("%-12s %12s %12s\n", "parameter", "start", "tuned");
        for (int p = 0; p < SAW_TUNE_NPAR; p++) {
            printf("%-12s %12.6g %12.6g", saw_tune_param_names[p], res.start.v[p], res.tuned.v[p]);
            if (res.held_why[p])
                printf("   held: %s", res.held_why[p]);
            printf("\n");
        }
        print_eval_text("before:", &res.before);
        print_eval_text("after:", &res.after);
        for (int k = 0; k < SAW_TUNE_NREQ; k++) {
            if (k == SAW_TUNE_REQ_SETTLE)
                printf("requirement: settling within %g s (band %g of the step)\n",
                       res.after.limit[k], sc.req_band);
            else if (k == SAW_TUNE_REQ_OVERSHOOT)
                printf("requirement: overshoot <= %g of the step\n", res.after.limit[k]);
            else
                printf("requirement: deflection <= %g deg\n", res.after.limit[k]);
            print_req_row("before", &res.before, k);
            print_req_row("after", &res.after, k);
        }
        if (res.after.n_excused)
            printf("windows excused (no TE authority within %g of V_rev): %d\n",
                   sc.req_te_margin, res.after.n_excused);
        printf("time saturated: before %.3f s, after %.3f s; clamped lookups: before %llu, "
               "after %llu\n",
               res.before.saturated_s, res.after.saturated_s,
               (unsigned long long)res.before.clamped, (unsigned long long)res.after.clamped);
    }

done:
    saw_tune_result_free(&res);
    saw_table_free(tab);
    saw_scenario_free(&sc);
    return status;
}
