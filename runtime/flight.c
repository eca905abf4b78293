/*
 * flight.c -- a closed-loop run and a Monte Carlo batch of a scenario file behind one call,
 * results as flat arrays and named scalars (saw/flight.h), for the language bindings.
 *
 * Everything here is composition: the scenario parser with its overrides (as saw-sim
 * run's options apply them), saw_sim_create / saw_sim_run, saw_mc_run. The summary and
 * window tables name the fields exactly as `saw-sim run --json` does, so a binding's
 * result and the program's JSON can be compared key by key.
 */
#include "saw/flight.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct saw_flight {
    saw_scenario sc;     /* parsed scenario with its overrides (owned) */
    saw_sim *sim;        /* the simulation on the caller's table */
    double *rows;        /* trace buffer, max_rows x SAW_SIM_NCOL */
    saw_sim_trace trace; /* the last run's trace (rows points into it) */
    saw_sim_metrics m;   /* the last run's metrics */
};

#define MAX_OVERRIDES 64

/* Overrides parsed into sec/key/val triplets over one private copy of the strings. */
typedef struct overrides {
    char *buf;
    saw_scenario_set set[MAX_OVERRIDES];
    int n;
} overrides;

static int parse_overrides(overrides *o, const char *const *items, int n, saw_error *err)
{
    memset(o, 0, sizeof *o);
    if (n < 0 || n > MAX_OVERRIDES)
        return saw_error_set(err, SAW_E_INVAL, "scenario overrides: at most %d, got %d",
                             MAX_OVERRIDES, n);
    size_t total = 0;
    for (int i = 0; i < n; i++) {
        if (!items[i])
            return saw_error_set(err, SAW_E_INVAL, "scenario override %d: NULL", i);
        total += strlen(items[i]) + 1;
    }
    o->buf = malloc(total + 1);
    if (!o->buf)
        return saw_error_set(err, SAW_E_NOMEM, "scenario overrides: out of memory");
    char *p = o->buf;
    for (int i = 0; i < n; i++) {
        strcpy(p, items[i]);
        char *eq = strchr(p, '=');
        char *dot = eq ? memchr(p, '.', (size_t)(eq - p)) : NULL;
        if (!eq || !dot || dot == p || dot + 1 == eq) {
            saw_error_set(err, SAW_E_INVAL, "scenario override '%s': expected section.key=value",
                          items[i]);
            free(o->buf);
            o->buf = NULL;
            return SAW_E_INVAL;
        }
        *dot = *eq = '\0';
        o->set[i] = (saw_scenario_set){p, dot + 1, eq + 1};
        p = eq + 1 + strlen(eq + 1) + 1;
    }
    o->n = n;
    return SAW_OK;
}

/* The scenario at path with the overrides applied; nothing to free on failure. */
static int load_scenario(saw_scenario *sc, const char *path, const char *const *items, int n,
                         saw_error *err)
{
    overrides o;
    int rc = parse_overrides(&o, items, n, err);
    if (rc != SAW_OK)
        return rc;
    rc = saw_scenario_load(sc, path, err);
    if (rc == SAW_OK && o.n > 0 && (rc = saw_scenario_override(sc, o.set, o.n, err)) != SAW_OK)
        saw_scenario_free(sc);
    free(o.buf);
    if (rc == SAW_OK && sc->aero == SAW_AEROMODE_DIRECT) {
        saw_scenario_free(sc);
        rc = saw_error_set(err, SAW_E_INVAL,
                           "%s: sim.aero = direct: direct solves need the generator library "
                           "(saw-sim run --aero direct --config FILE); here: table or linear",
                           path);
    }
    return rc;
}

static int parse_strategy(const char *name, int *strategy, saw_error *err)
{
    *strategy = -1;
    if (!name)
        return SAW_OK;
    if ((*strategy = saw_scenario_strategy_parse(name)) < 0)
        return saw_error_set(err, SAW_E_INVAL,
                             "strategy: must be te, le, te-reversal or allocate, got '%s'", name);
    return SAW_OK;
}

int saw_flight_create(saw_flight **out, const saw_table *t, const char *scenario_path,
                      const char *const *overrides_, int n_overrides, const char *strategy,
                      saw_error *err)
{
    *out = NULL;
    int strat;
    int rc = parse_strategy(strategy, &strat, err);
    if (rc != SAW_OK)
        return rc;
    saw_flight *f = calloc(1, sizeof *f);
    if (!f)
        return saw_error_set(err, SAW_E_NOMEM, "flight: out of memory");
    if ((rc = load_scenario(&f->sc, scenario_path, overrides_, n_overrides, err)) != SAW_OK) {
        free(f);
        return rc;
    }
    saw_sim_options so;
    saw_sim_options_default(&so);
    so.table = t;
    so.strategy = strat;
    if ((rc = saw_sim_create(&f->sim, &f->sc, &so, err)) != SAW_OK) {
        saw_flight_free(f);
        return rc;
    }
    const size_t nr = saw_sim_trace_rows(&f->sc);
    f->rows = malloc(nr * SAW_SIM_NCOL * sizeof(double));
    if (!f->rows) {
        saw_flight_free(f);
        return saw_error_set(err, SAW_E_NOMEM, "flight: out of memory for %zu trace rows", nr);
    }
    f->trace = (saw_sim_trace){f->rows, nr, 0, 0};
    *out = f;
    return SAW_OK;
}

void saw_flight_free(saw_flight *f)
{
    if (!f)
        return;
    saw_sim_free(f->sim);
    saw_scenario_free(&f->sc);
    free(f->rows);
    free(f);
}

int saw_flight_run(saw_flight *f, int64_t seed, uint64_t run, saw_error *err)
{
    f->trace.n_rows = f->trace.dropped = 0;
    const uint64_t s = seed >= 0 ? (uint64_t)seed : f->sc.seed;
    return saw_sim_run(f->sim, s, run, NULL, &f->trace, &f->m, err);
}

size_t saw_flight_rows(const saw_flight *f)
{
    return f->trace.n_rows;
}
const double *saw_flight_trace(const saw_flight *f)
{
    return f->rows;
}
const saw_scenario *saw_flight_scenario(const saw_flight *f)
{
    return &f->sc;
}
const saw_sim *saw_flight_sim(const saw_flight *f)
{
    return f->sim;
}
const saw_sim_metrics *saw_flight_metrics(const saw_flight *f)
{
    return &f->m;
}

/* ---- named scalars: the keys of saw-sim run --json ---------------------------------- */

static const char *const summary_names[] = {
    "steps",          "rms_err_deg_s",   "max_err_deg_s",     "max_err_settled_deg_s",
    "settle_worst_s", "windows_tracked", "windows",           "saturated_s",
    "max_tef_deg",    "max_lef_deg",     "v_te_reversal_m_s", "diverged",
    "lookups",        "clamped_tef",     "clamped_lef",       "clamped_alpha",
    "clamped_speed",  "bad_cells",       "max_p_deg_s",       "t_end_s"};
enum { NSUMMARY = sizeof summary_names / sizeof summary_names[0] };

int saw_flight_summary_count(void)
{
    return NSUMMARY;
}

const char *saw_flight_summary_name(int i)
{
    return i >= 0 && i < NSUMMARY ? summary_names[i] : NULL;
}

double saw_flight_summary_value(const saw_flight *f, int i)
{
    const saw_sim_metrics *m = &f->m;
    const double v[NSUMMARY] = {(double)m->steps,      m->rms_err_deg_s,
                                m->max_err_deg_s,      m->max_err_settled_deg_s,
                                m->settle_worst_s,     m->n_tracked,
                                m->n_windows,          m->saturated_s,
                                m->max_tef_deg,        m->max_lef_deg,
                                m->v_rev_m_s,          m->diverged,
                                (double)m->lookups,    (double)m->clamped[0],
                                (double)m->clamped[1], (double)m->clamped[2],
                                (double)m->clamped[3], (double)m->bad_cells,
                                m->max_p_deg_s,        m->t_end_s};
    return i >= 0 && i < NSUMMARY ? v[i] : NAN;
}

static const char *const window_names[] = {
    "t0_s",      "t1_s",      "jump_deg_s", "settle_s",     "max_err_after_deg_s",
    "v_min_m_s", "v_max_m_s", "rev_margin", "te_authority", "tracked"};
enum { NWINDOW = sizeof window_names / sizeof window_names[0] };

int saw_flight_window_count(void)
{
    return NWINDOW;
}

const char *saw_flight_window_name(int j)
{
    return j >= 0 && j < NWINDOW ? window_names[j] : NULL;
}

int saw_flight_windows(const saw_flight *f)
{
    return f->m.n_windows;
}

double saw_flight_window_value(const saw_flight *f, int w, int j)
{
    if (w < 0 || w >= f->m.n_windows || j < 0 || j >= NWINDOW)
        return NAN;
    const saw_sim_window *x = &f->m.win[w];
    const double v[NWINDOW] = {
        x->t0_s,      x->t1_s,      x->jump_deg_s, x->settle_s,     x->max_err_after_deg_s,
        x->v_min_m_s, x->v_max_m_s, x->rev_margin, x->te_authority, x->tracked};
    return v[j];
}

/* ---- Monte Carlo ------------------------------------------------------------------- */

int saw_flight_mc(saw_mc_result **out, const saw_table *t, const char *scenario_path,
                  const char *const *overrides_, int n_overrides, const char *strategy, long runs,
                  int64_t seed, int threads, const double *cv, double w20_m_s, int envelope_max,
                  saw_error *err)
{
    *out = NULL;
    int strat;
    int rc = parse_strategy(strategy, &strat, err);
    if (rc != SAW_OK)
        return rc;
    if (!isnan(w20_m_s) && !(w20_m_s >= 0 && isfinite(w20_m_s)))
        return saw_error_set(err, SAW_E_INVAL, "turbulence: W20 must be >= 0 m/s, got %g", w20_m_s);
    saw_scenario sc;
    if ((rc = load_scenario(&sc, scenario_path, overrides_, n_overrides, err)) != SAW_OK)
        return rc;
    if (!isnan(w20_m_s))
        sc.w20_m_s = w20_m_s; /* as saw-sim mc --turbulence sets it */
    saw_mc_options mo;
    saw_mc_options_default(&mo);
    mo.runs = runs;
    mo.seed = seed >= 0 ? (uint64_t)seed : sc.seed;
    mo.threads = threads;
    mo.envelope_max = envelope_max;
    if (cv)
        memcpy(mo.cv, cv, sizeof mo.cv);
    saw_sim_options so;
    saw_sim_options_default(&so);
    so.table = t;
    so.strategy = strat;
    rc = saw_mc_run(&sc, &so, &mo, out, err);
    saw_scenario_free(&sc);
    return rc;
}

long saw_flight_mc_runs(const saw_mc_result *r, long *n_ok)
{
    if (n_ok)
        *n_ok = r->n_ok;
    return r->runs;
}

const double *saw_flight_mc_metric(const saw_mc_result *r, int k)
{
    return k >= 0 && k < SAW_MC_NMETRIC ? r->metric + (size_t)k * (size_t)r->runs : NULL;
}

const double *saw_flight_mc_disp(const saw_mc_result *r, int k)
{
    return k >= 0 && k < SAW_MC_NDISP ? r->disp + (size_t)k * (size_t)r->runs : NULL;
}

const int32_t *saw_flight_mc_status(const saw_mc_result *r)
{
    return r->status;
}

double saw_flight_mc_stat(const saw_mc_result *r, int k, int s)
{
    return k >= 0 && k < SAW_MC_NMETRIC && s >= 0 && s < SAW_MC_NSTAT ? r->stat[k][s] : NAN;
}

long saw_flight_mc_worst(const saw_mc_result *r, int k)
{
    return k >= 0 && k < SAW_MC_NMETRIC ? r->worst[k] : -1;
}

int saw_flight_mc_envelope(const saw_mc_result *r, const double **t, const double **ref,
                           const double *env[SAW_MC_NENV])
{
    *t = r->env_t;
    *ref = r->env_ref;
    for (int k = 0; k < SAW_MC_NENV; k++)
        env[k] = r->env[k];
    return r->n_env;
}

double saw_flight_mc_v_rev(const saw_mc_result *r)
{
    return r->v_rev_m_s;
}
const char *saw_flight_mc_first_error(const saw_mc_result *r)
{
    return r->first_error;
}
