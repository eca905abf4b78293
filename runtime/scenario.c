/*
 * scenario.c -- the roll-scenario INI file (see saw/scenario.h, docs/scenario.md).
 *
 * Parsing is two passes: libinih delivers every (section, key, value) with the line it was
 * read from (saw_ini_parse: inih calls the handler right after reading the line), all
 * are stored, then each known key is looked up, parsed strictly and range-checked; any
 * key left unused is reported as unknown. Numbered sections ([segment.N], [event.N],
 * [reference.N], [gust.N]) are taken in the order of N. Nothing is written to *out
 * before everything validated.
 */
#include "saw/scenario.h"
#include "saw/ini.h"
#include "saw/io.h"

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "saw/units.h" /* DEG */

static const char *const strategy_names[SAW_STRAT_N] = {"te", "le", "te-reversal", "allocate"};
static const char *const aero_names[SAW_AEROMODE_N] = {"table", "direct", "linear"};

int saw_scenario_strategy_parse(const char *name)
{
    for (int i = 0; i < SAW_STRAT_N; i++)
        if (name && !strcmp(name, strategy_names[i]))
            return i;
    return -1;
}
const char *saw_scenario_strategy_name(int s)
{
    return (s >= 0 && s < SAW_STRAT_N) ? strategy_names[s] : "?";
}
int saw_scenario_aero_parse(const char *name)
{
    for (int i = 0; i < SAW_AEROMODE_N; i++)
        if (name && !strcmp(name, aero_names[i]))
            return i;
    return -1;
}
const char *saw_scenario_aero_name(int m)
{
    return (m >= 0 && m < SAW_AEROMODE_N) ? aero_names[m] : "?";
}

/* ---- raw entries ------------------------------------------------------------------- */

typedef struct entry {
    char sec[64];
    char key[64];
    char val[256];
    int line;
    int used;
} entry;

typedef struct parser {
    const char *name; /* file name for messages */
    entry *e;
    int n, cap;
    int *slot; /* open-addressing index of e by (sec, key): -1 empty; 2 * cap slots */
    int fail;  /* SAW_E_NOMEM / SAW_E_INVAL during the handler */
    saw_error *err;
} parser;

/* FNV-1a of "sec\0key": the index keeps duplicate detection and lookups linear in the
 * number of keys (a scan per key made a 100 000-key file take minutes). */
static unsigned hash_key(const char *sec, const char *key)
{
    unsigned h = 2166136261u;
    for (const char *c = sec; *c; c++)
        h = (h ^ (unsigned char)*c) * 16777619u;
    h = (h ^ 0xffu) * 16777619u;
    for (const char *c = key; *c; c++)
        h = (h ^ (unsigned char)*c) * 16777619u;
    return h;
}

static int lookup(const parser *P, const char *sec, const char *key)
{
    if (!P->slot)
        return -1;
    unsigned mask = (unsigned)(2 * P->cap - 1);
    for (unsigned i = hash_key(sec, key) & mask;; i = (i + 1) & mask) {
        int k = P->slot[i];
        if (k < 0 || (!strcmp(P->e[k].sec, sec) && !strcmp(P->e[k].key, key)))
            return k;
    }
}

static void index_add(parser *P, int k)
{
    unsigned mask = (unsigned)(2 * P->cap - 1);
    unsigned i = hash_key(P->e[k].sec, P->e[k].key) & mask;
    while (P->slot[i] >= 0)
        i = (i + 1) & mask;
    P->slot[i] = k;
}

/* Room for one more entry; the index is rebuilt at each doubling (cap a power of 2). */
static int grow(parser *P)
{
    if (P->n < P->cap)
        return SAW_OK;
    int nc = P->cap ? 2 * P->cap : 64;
    entry *ne = realloc(P->e, (size_t)nc * sizeof *ne);
    int *ns = ne ? malloc((size_t)(2 * nc) * sizeof *ns) : NULL;
    if (!ns) {
        if (ne)
            P->e = ne;
        return SAW_E_NOMEM;
    }
    P->e = ne;
    free(P->slot);
    P->slot = ns;
    P->cap = nc;
    for (int i = 0; i < 2 * nc; i++)
        ns[i] = -1;
    for (int k = 0; k < P->n; k++)
        index_add(P, k);
    return SAW_OK;
}

static int handler(void *user, const char *sec, const char *key, const char *val, int line)
{
    parser *P = user;
    if (P->fail)
        return 0;
    if (strlen(sec) >= sizeof P->e[0].sec || strlen(key) >= sizeof P->e[0].key ||
        strlen(val) >= sizeof P->e[0].val) {
        P->fail = saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s: name or value too long", P->name,
                                line, key);
        return 0;
    }
    int dup = lookup(P, sec, key);
    if (dup >= 0) {
        P->fail =
            saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s.%s: duplicate key (first on line %d)",
                          P->name, line, sec, key, P->e[dup].line);
        return 0;
    }
    if (grow(P) != SAW_OK) {
        P->fail = saw_error_set(P->err, SAW_E_NOMEM, "%s: out of memory", P->name);
        return 0;
    }
    entry *e = &P->e[P->n];
    strcpy(e->sec, sec);
    strcpy(e->key, key);
    strcpy(e->val, val);
    e->line = line;
    e->used = 0;
    index_add(P, P->n++);
    return 1;
}

static entry *find(parser *P, const char *sec, const char *key)
{
    int k = lookup(P, sec, key);
    if (k < 0)
        return NULL;
    P->e[k].used = 1;
    return &P->e[k];
}

/* First line of a section (for messages about missing keys), or 0. */
static int sec_line(const parser *P, const char *sec)
{
    for (int i = 0; i < P->n; i++)
        if (!strcmp(P->e[i].sec, sec))
            return P->e[i].line;
    return 0;
}

static int bad(parser *P, const entry *e, const char *fmt, const char *got)
{
    if (e->line < 0)
        return saw_error_set(P->err, SAW_E_INVAL, "%s: %s.%s (from the command line): %s, got '%s'",
                             P->name, e->sec, e->key, fmt, got);
    if (!got[0])
        return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s.%s: %s", P->name, e->line, e->sec,
                             e->key, fmt);
    return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s.%s: %s, got '%s'", P->name, e->line,
                         e->sec, e->key, fmt, got);
}

static int missing(parser *P, const char *sec, const char *key, const char *why)
{
    int l = sec_line(P, sec);
    if (l)
        return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s.%s: required%s", P->name, l, sec, key,
                             why);
    return saw_error_set(P->err, SAW_E_INVAL, "%s: %s.%s: required%s", P->name, sec, key, why);
}

/* Range flags. */
enum { R_ANY = 0, R_GT0, R_GE0, R_UNIT, R_GE1, R_POSINF };

/* Strict number; "inf" only where allowed (R_POSINF: > 0 or inf). Missing -> def (a NaN
 * def with req marks it required). */
static int get_num(parser *P, const char *sec, const char *key, double def, int range, double *out)
{
    entry *e = find(P, sec, key);
    if (!e) {
        *out = def;
        return SAW_OK;
    }
    char *end = NULL;
    errno = 0;
    double v = strtod(e->val, &end);
    while (end && (*end == ' ' || *end == '\t'))
        end++;
    if (end == e->val || *end || errno == ERANGE || isnan(v))
        return bad(P, e, "expected a number", e->val);
    if (isinf(v) && !(range == R_POSINF && v > 0))
        return bad(P, e, "must be finite", e->val);
    switch (range) {
    case R_GT0:
    case R_POSINF:
        if (!(v > 0))
            return bad(P, e, "must be > 0", e->val);
        break;
    case R_GE0:
        if (!(v >= 0))
            return bad(P, e, "must be >= 0", e->val);
        break;
    case R_UNIT:
        if (!(v > 0 && v < 1))
            return bad(P, e, "must be in (0, 1)", e->val);
        break;
    case R_GE1:
        if (!(v >= 1))
            return bad(P, e, "must be >= 1", e->val);
        break;
    default:
        break;
    }
    *out = v;
    return SAW_OK;
}

static int get_req(parser *P, const char *sec, const char *key, int range, double *out,
                   const char *why)
{
    entry *e = find(P, sec, key);
    if (!e)
        return missing(P, sec, key, why);
    e->used = 0; /* get_num marks it again */
    return get_num(P, sec, key, NAN, range, out);
}

static int get_int(parser *P, const char *sec, const char *key, long def, long lo, long hi,
                   long *out)
{
    entry *e = find(P, sec, key);
    if (!e) {
        *out = def;
        return SAW_OK;
    }
    char *end = NULL;
    errno = 0;
    long long v = strtoll(e->val, &end, 10);
    if (end == e->val || *end || errno == ERANGE || v < lo || v > hi) {
        char msg[96];
        snprintf(msg, sizeof msg, "expected an integer in [%ld, %ld]", lo, hi);
        return bad(P, e, msg, e->val);
    }
    *out = (long)v;
    return SAW_OK;
}

/* Choice among names; missing -> def. */
static int get_choice(parser *P, const char *sec, const char *key, const char *const *names, int n,
                      int def, int *out)
{
    entry *e = find(P, sec, key);
    if (!e) {
        *out = def;
        return SAW_OK;
    }
    for (int i = 0; i < n; i++)
        if (!strcasecmp(e->val, names[i])) {
            *out = i;
            return SAW_OK;
        }
    char msg[200] = "must be one of";
    for (int i = 0; i < n; i++) {
        strncat(msg, i ? ", " : " ", sizeof msg - strlen(msg) - 1);
        strncat(msg, names[i], sizeof msg - strlen(msg) - 1);
    }
    return bad(P, e, msg, e->val);
}

static int get_bool(parser *P, const char *sec, const char *key, int def, int *out)
{
    static const char *const names[] = {"false", "true", "no", "yes", "0", "1", "off", "on"};
    int k = def;
    int rc = get_choice(P, sec, key, names, 8, def, &k);
    if (rc)
        return rc;
    *out = find(P, sec, key) ? (k & 1) : def;
    return SAW_OK;
}

/* Numbered sections "<prefix>.N", N >= 1, sorted by N. Returns count or negative status. */
static int numbered(parser *P, const char *prefix, int max, char names[][64])
{
    int nums[SAW_SCN_MAX_LEVEL];
    int n = 0;
    size_t lp = strlen(prefix);
    for (int i = 0; i < P->n; i++) {
        const char *s = P->e[i].sec;
        if (strncmp(s, prefix, lp) || s[lp] != '.')
            continue;
        int seen = 0;
        for (int j = 0; j < n; j++)
            if (!strcmp(names[j], s))
                seen = 1;
        if (seen)
            continue;
        char *end = NULL;
        long v = strtol(s + lp + 1, &end, 10);
        if (end == s + lp + 1 || *end || v < 1 || v > 100000)
            return saw_error_set(P->err, SAW_E_INVAL,
                                 "%s:%d: [%s]: section number must be an integer >= 1", P->name,
                                 P->e[i].line, s);
        for (int j = 0; j < n; j++)
            if (nums[j] == v)
                return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: [%s]: same number as [%s]",
                                     P->name, P->e[i].line, s, names[j]);
        if (n == max)
            return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: [%s]: at most %d %s sections",
                                 P->name, P->e[i].line, s, max, prefix);
        nums[n] = (int)v;
        strcpy(names[n], s);
        n++;
    }
    /* insertion sort by number */
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && nums[j - 1] > nums[j]; j--) {
            int t = nums[j];
            nums[j] = nums[j - 1];
            nums[j - 1] = t;
            char tmp[64];
            strcpy(tmp, names[j]);
            strcpy(names[j], names[j - 1]);
            strcpy(names[j - 1], tmp);
        }
    return n;
}

/* splitmix64 (Steele, Lea & Flood 2014): the random event's levels from its seed. */
static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

#define TRY(x)                                                                                     \
    do {                                                                                           \
        int rc_ = (x);                                                                             \
        if (rc_ < 0)                                                                               \
            return rc_;                                                                            \
    } while (0)

/* [sim]: time step, strategy, aerodynamics, recording. */
static int parse_sim(parser *P, saw_scenario *s)
{
    long l;
    TRY(get_num(P, "sim", "dt_s", 1e-3, R_GT0, &s->dt_s));
    TRY(get_choice(P, "sim", "strategy", strategy_names, SAW_STRAT_N, SAW_STRAT_ALLOCATE,
                   &s->strategy));
    TRY(get_choice(P, "sim", "aero", aero_names, SAW_AEROMODE_N, SAW_AEROMODE_TABLE, &s->aero));
    static const char *const evals[] = {"stage", "step", "auto"};
    TRY(get_choice(P, "sim", "aero_eval", evals, 3, SAW_EVAL_AUTO, &s->aero_eval));
    static const char *const offgrid[] = {"clamp", "refuse"};
    TRY(get_choice(P, "sim", "offgrid", offgrid, 2, 0, &s->refuse_offgrid));
    TRY(get_int(P, "sim", "record_every", 1, 1, 1000000, &l));
    s->record_every = (int)l;
    return SAW_OK;
}

/* [aircraft]: mass, inertia, air. */
static int parse_aircraft(parser *P, saw_scenario *s)
{
    TRY(get_num(P, "aircraft", "mass_kg", NAN, R_GT0, &s->mass_kg));
    TRY(get_num(P, "aircraft", "Ixx_kgm2", NAN, R_GT0, &s->Ixx_kgm2));
    TRY(get_num(P, "aircraft", "rho_kg_m3", NAN, R_GT0, &s->rho_kg_m3));
    TRY(get_num(P, "aircraft", "g_m_s2", 9.80665, R_GT0, &s->g_m_s2));
    return SAW_OK;
}

/* [trim]: how the initial state is trimmed. */
static int parse_trim(parser *P, saw_scenario *s)
{
    double v;
    static const char *const trims[] = {"lift", "fixed"};
    TRY(get_choice(P, "trim", "mode", trims, 2, SAW_TRIM_LIFT, &s->trim_mode));
    TRY(get_num(P, "trim", "alpha_deg", 2.0, R_ANY, &v));
    if (fabs(v) >= 90)
        return bad(P, find(P, "trim", "alpha_deg"), "must be in (-90, 90)",
                   find(P, "trim", "alpha_deg")->val);
    s->trim_alpha_rad = v * DEG;
    TRY(get_num(P, "trim", "dv_m_s", 0.1, R_GT0, &s->trim_dv_m_s));
    return SAW_OK;
}

/* [speed] + [segment.N]: the speed schedule; then sim.duration_s, which defaults to its end. */
static int parse_speed(parser *P, saw_scenario *s)
{
    char names[SAW_SCN_MAX_LEVEL][64];
    TRY(get_req(P, "speed", "initial_m_s", R_GT0, &s->v_initial_m_s, ""));
    int ns = numbered(P, "segment", SAW_SCN_MAX_SEG, names);
    TRY(ns);
    double t = 0, vcur = s->v_initial_m_s;
    for (int i = 0; i < ns; i++) {
        static const char *const kinds[] = {"hold", "ramp"};
        int kind;
        const char *sec = names[i];
        if (!find(P, sec, "kind"))
            return missing(P, sec, "kind", " (hold or ramp)");
        TRY(get_choice(P, sec, "kind", kinds, 2, 0, &kind));
        double dur = NAN, vt = vcur, acc = NAN;
        if (kind == 0) {
            TRY(get_req(P, sec, "duration_s", R_GT0, &dur, ""));
        } else {
            TRY(get_req(P, sec, "speed_m_s", R_GT0, &vt, " (ramp target)"));
            TRY(get_num(P, sec, "duration_s", NAN, R_GT0, &dur));
            TRY(get_num(P, sec, "accel_m_s2", NAN, R_GT0, &acc));
            if (isnan(dur) == isnan(acc))
                return saw_error_set(P->err, SAW_E_INVAL,
                                     "%s:%d: %s: give exactly one of duration_s, accel_m_s2",
                                     P->name, sec_line(P, sec), sec);
            if (isnan(dur)) {
                if (vt == vcur)
                    return bad(P, find(P, sec, "speed_m_s"),
                               "must differ from the current speed to use accel_m_s2",
                               find(P, sec, "speed_m_s")->val);
                dur = fabs(vt - vcur) / acc;
            }
        }
        s->seg[i] = (saw_scn_segment){t, t + dur, vcur, vt};
        t += dur;
        vcur = vt;
    }
    s->n_seg = ns;
    TRY(get_num(P, "sim", "duration_s", ns ? t : NAN, R_GT0, &s->duration_s));
    if (isnan(s->duration_s))
        return missing(P, "sim", "duration_s", " (no [segment.N] to take it from)");
    /* either key may be a default (no line): blame the one that was written */
    entry *edt = find(P, "sim", "dt_s"), *edur = find(P, "sim", "duration_s");
    if (s->dt_s > s->duration_s) {
        if (edt)
            return bad(P, edt, "must not exceed sim.duration_s", edt->val);
        if (edur)
            return bad(P, edur, "must be >= sim.dt_s (default 0.001)", edur->val);
        return saw_error_set(P->err, SAW_E_INVAL,
                             "%s: sim.duration_s: the schedule lasts %.9g s, less than dt_s",
                             P->name, s->duration_s);
    }
    if (s->duration_s / s->dt_s > 1e9) {
        if (edt)
            return bad(P, edt, "more than 1e9 steps of sim.duration_s", edt->val);
        if (edur)
            return bad(P, edur, "more than 1e9 steps of sim.dt_s", edur->val);
        return saw_error_set(P->err, SAW_E_INVAL,
                             "%s: sim.duration_s: the schedule lasts %.9g s, more than 1e9 "
                             "steps of sim.dt_s",
                             P->name, s->duration_s);
    }
    return SAW_OK;
}

/* [event.N]: vertical-gust events (pulses, random levels). */
static int parse_events(parser *P, saw_scenario *s)
{
    char names[SAW_SCN_MAX_LEVEL][64];
    long l;
    int ne = numbered(P, "event", SAW_SCN_MAX_EVENT, names);
    TRY(ne);
    s->n_rnd = 0;
    for (int i = 0; i < ne; i++) {
        static const char *const kinds[] = {"pulse", "random"};
        const char *sec = names[i];
        saw_scn_event *ev = &s->event[i];
        memset(ev, 0, sizeof *ev);
        if (!find(P, sec, "kind"))
            return missing(P, sec, "kind", " (pulse or random)");
        TRY(get_choice(P, sec, "kind", kinds, 2, 0, &ev->kind));
        TRY(get_req(P, sec, "t_s", R_GE0, &ev->t0_s, ""));
        TRY(get_req(P, sec, "duration_s", R_GT0, &ev->duration_s, ""));
        TRY(get_req(P, sec, "amplitude_m_s", R_ANY, &ev->amp_m_s, ""));
        TRY(get_num(P, sec, "rise_s", 0.0, R_GE0, &ev->rise_s));
        if (ev->kind == SAW_EV_PULSE) {
            if (2 * ev->rise_s > ev->duration_s)
                return bad(P, find(P, sec, "rise_s"), "must be <= duration_s / 2",
                           find(P, sec, "rise_s")->val);
        } else {
            if (ev->amp_m_s <= 0)
                return bad(P, find(P, sec, "amplitude_m_s"), "must be > 0 for a random event",
                           find(P, sec, "amplitude_m_s")->val);
            TRY(get_req(P, sec, "hold_s", R_GT0, &ev->hold_s, ""));
            if (ev->rise_s > ev->hold_s)
                return bad(P, find(P, sec, "rise_s"), "must be <= hold_s",
                           find(P, sec, "rise_s")->val);
            TRY(get_int(P, sec, "seed", 1, 0, 0x7fffffffL, &l));
            ev->seed = (uint64_t)l;
            /* count in double first: a huge duration/hold must not overflow an int */
            double nld = ceil(ev->duration_s / ev->hold_s - 1e-9);
            int nl = nld < 1 ? 1 : nld > SAW_SCN_MAX_RANDOM ? SAW_SCN_MAX_RANDOM + 1 : (int)nld;
            if (s->n_rnd + nl > SAW_SCN_MAX_RANDOM)
                return bad(P, find(P, sec, "hold_s"), "too many random levels (duration/hold)",
                           find(P, sec, "hold_s")->val);
            ev->first_level = s->n_rnd;
            ev->n_levels = nl;
            uint64_t x = ev->seed;
            double mx = 0;
            for (int k = 0; k < nl; k++) {
                double u = (double)(splitmix64(&x) >> 11) * 0x1.0p-53;
                s->rnd_level[s->n_rnd + k] = u;
                if (u > mx)
                    mx = u;
            }
            /* "up to" the amplitude: the largest level is exactly it */
            for (int k = 0; k < nl; k++)
                s->rnd_level[s->n_rnd + k] = mx > 0 ? s->rnd_level[s->n_rnd + k] / mx : 1.0;
            s->n_rnd += nl;
        }
    }
    s->n_event = ne;
    return SAW_OK;
}

/* [reference] + [reference.N]: the roll-rate reference. */
static int parse_reference(parser *P, saw_scenario *s)
{
    char names[SAW_SCN_MAX_LEVEL][64];
    double v;
    TRY(get_num(P, "reference", "initial_deg_s", 0.0, R_ANY, &v));
    s->ref_initial_rad_s = v * DEG;
    int nr = numbered(P, "reference", SAW_SCN_MAX_LEVEL, names);
    TRY(nr);
    double level = s->ref_initial_rad_s, tend = 0;
    const char *prev = "start";
    s->n_level = s->n_sine = 0;
    for (int i = 0; i < nr; i++) {
        static const char *const kinds[] = {"step", "ramp", "square", "sine"};
        const char *sec = names[i];
        int kind;
        if (!find(P, sec, "kind"))
            return missing(P, sec, "kind", " (step, ramp, square or sine)");
        TRY(get_choice(P, sec, "kind", kinds, 4, 0, &kind));
        double t0;
        TRY(get_req(P, sec, "t_s", R_GE0, &t0, ""));
        if (kind != 3 && t0 < tend - 1e-12) {
            char msg[160];
            snprintf(msg, sizeof msg, "must be >= %.9g (end of %.63s)", tend, prev);
            return bad(P, find(P, sec, "t_s"), msg, find(P, sec, "t_s")->val);
        }
        if (kind == 0) {
            TRY(get_req(P, sec, "value_deg_s", R_ANY, &v, ""));
            if (s->n_level == SAW_SCN_MAX_LEVEL)
                return bad(P, find(P, sec, "t_s"), "too many reference pieces", "");
            s->level[s->n_level++] = (saw_scn_level){t0, t0, v * DEG, v * DEG, 1, v * DEG - level};
            level = v * DEG;
            tend = t0;
        } else if (kind == 1) {
            double dur;
            TRY(get_req(P, sec, "duration_s", R_GT0, &dur, ""));
            TRY(get_req(P, sec, "value_deg_s", R_ANY, &v, ""));
            if (s->n_level == SAW_SCN_MAX_LEVEL)
                return bad(P, find(P, sec, "t_s"), "too many reference pieces", "");
            s->level[s->n_level++] = (saw_scn_level){t0, t0 + dur, level, v * DEG, 0, 0};
            level = v * DEG;
            tend = t0 + dur;
        } else if (kind == 2) {
            double dur, amp, per, off;
            TRY(get_req(P, sec, "duration_s", R_GT0, &dur, ""));
            TRY(get_req(P, sec, "amplitude_deg_s", R_ANY, &amp, ""));
            TRY(get_req(P, sec, "period_s", R_GT0, &per, ""));
            TRY(get_num(P, sec, "offset_deg_s", 0.0, R_ANY, &off));
            double nsd = ceil(dur / (per / 2) - 1e-9); /* in double: no int overflow */
            int nstep = nsd < 1 ? 1 : nsd > SAW_SCN_MAX_LEVEL ? SAW_SCN_MAX_LEVEL + 1 : (int)nsd;
            if (s->n_level + nstep > SAW_SCN_MAX_LEVEL)
                return bad(P, find(P, sec, "period_s"), "too many steps (duration/period)",
                           find(P, sec, "period_s")->val);
            for (int k = 0; k < nstep; k++) {
                double tk = t0 + k * per / 2;
                double vk = (off + ((k & 1) ? -amp : amp)) * DEG;
                s->level[s->n_level++] = (saw_scn_level){tk, tk, vk, vk, 1, vk - level};
                level = vk;
                tend = tk;
            }
        } else {
            double dur, amp, per;
            TRY(get_req(P, sec, "duration_s", R_GT0, &dur, ""));
            TRY(get_req(P, sec, "amplitude_deg_s", R_ANY, &amp, ""));
            TRY(get_req(P, sec, "period_s", R_GT0, &per, ""));
            if (s->n_sine == SAW_SCN_MAX_SINE)
                return bad(P, find(P, sec, "t_s"), "too many sines", "");
            s->sine[s->n_sine++] = (saw_scn_sine){t0, t0 + dur, amp * DEG, per};
        }
        prev = sec;
    }
    return SAW_OK;
}

/* [turbulence] + [gust.N]: Dryden turbulence and discrete gusts. */
static int parse_turbulence(parser *P, saw_scenario *s)
{
    char names[SAW_SCN_MAX_LEVEL][64];
    double v;
    long l;
    static const char *const levels[] = {"none", "light", "moderate", "severe"};
    static const double w20[] = {0.0, 15.0 * 1852.0 / 3600.0, 30.0 * 1852.0 / 3600.0,
                                 45.0 * 1852.0 / 3600.0}; /* MIL-F-8785C W20 [kt] -> m/s */
    int lv;
    TRY(get_choice(P, "turbulence", "intensity", levels, 4, 0, &lv));
    TRY(get_num(P, "turbulence", "w20_m_s", w20[lv], R_GE0, &s->w20_m_s));
    if (find(P, "turbulence", "w20_m_s") && find(P, "turbulence", "intensity"))
        return saw_error_set(P->err, SAW_E_INVAL,
                             "%s:%d: turbulence: give intensity or w20_m_s, not both", P->name,
                             find(P, "turbulence", "w20_m_s")->line);
    TRY(get_num(P, "turbulence", "height_m", 100.0, R_GT0, &s->turb_height_m));
    if (s->turb_height_m > 1000 * 0.3048)
        return bad(P, find(P, "turbulence", "height_m"),
                   "must be <= 304.8 (low-altitude model, h < 1000 ft)",
                   find(P, "turbulence", "height_m")->val);
    TRY(get_num(P, "turbulence", "span_m", NAN, R_GT0, &s->turb_span_m));
    TRY(get_int(P, "turbulence", "seed", 1, 0, 0x7fffffffL, &l));
    s->seed = (uint64_t)l;
    int ng = numbered(P, "gust", SAW_SCN_MAX_GUST, names);
    TRY(ng);
    for (int i = 0; i < ng; i++) {
        const char *sec = names[i];
        saw_scn_gust *g = &s->gust[i];
        TRY(get_req(P, sec, "t_s", R_GE0, &g->t0_s, ""));
        TRY(get_req(P, sec, "length_m", R_GT0, &g->length_m, ""));
        TRY(get_num(P, sec, "u_m_s", 0.0, R_ANY, &g->u_m_s));
        TRY(get_num(P, sec, "w_m_s", 0.0, R_ANY, &g->w_m_s));
        TRY(get_num(P, sec, "p_deg_s", 0.0, R_ANY, &v));
        g->p_rad_s = v * DEG;
        TRY(get_bool(P, sec, "ramp_down", 0, &g->ramp_down));
    }
    s->n_gust = ng;
    return SAW_OK;
}

/* [controller]: the PID roll-rate controller. */
static int parse_controller(parser *P, saw_scenario *s)
{
    TRY(get_num(P, "controller", "kp_per_s", 10.0, R_GE0, &s->kp_per_s));
    TRY(get_num(P, "controller", "ki_per_s2", 20.0, R_GE0, &s->ki_per_s2));
    TRY(get_num(P, "controller", "kd", 0.0, R_GE0, &s->kd));
    TRY(get_num(P, "controller", "tau_d_s", 0.01, R_GT0, &s->tau_d_s));
    static const char *const don[] = {"measurement", "error"};
    TRY(get_choice(P, "controller", "derivative_on", don, 2, SAW_DERIV_MEASUREMENT, &s->deriv_on));
    static const char *const aw[] = {"backcalc", "clamp", "none"};
    TRY(get_choice(P, "controller", "antiwindup", aw, 3, SAW_AW_BACKCALC, &s->antiwindup));
    TRY(get_num(P, "controller", "tt_s", 0.1, R_GT0, &s->tt_s));
    double vref;
    TRY(get_num(P, "controller", "v_ref_m_s", NAN, R_GT0, &vref));
    s->v_ref_m_s = vref;
    TRY(get_num(P, "controller", "q_ref_Pa", NAN, R_GT0, &s->q_ref_Pa));
    if (!isnan(vref) && !isnan(s->q_ref_Pa))
        return saw_error_set(P->err, SAW_E_INVAL,
                             "%s:%d: controller: give v_ref_m_s or q_ref_Pa, not both", P->name,
                             find(P, "controller", "q_ref_Pa")->line);
    TRY(get_num(P, "controller", "schedule_k", 1.0, R_ANY, &s->schedule_k));
    if (fabs(s->schedule_k) > 4)
        return bad(P, find(P, "controller", "schedule_k"), "must be in [-4, 4]",
                   find(P, "controller", "schedule_k")->val);
    TRY(get_num(P, "controller", "eff_floor", 0.1, R_UNIT, &s->eff_floor));
    TRY(get_num(P, "controller", "w_te", 1.0, R_GT0, &s->w_te));
    TRY(get_num(P, "controller", "w_le", 1.0, R_GT0, &s->w_le));
    return SAW_OK;
}

/* [actuator]: lag, rate and deflection limits. */
static int parse_actuator(parser *P, saw_scenario *s)
{
    double v;
    TRY(get_num(P, "actuator", "tau_s", 0.02, R_GE0, &s->act_tau_s));
    TRY(get_num(P, "actuator", "rate_deg_s", 200.0, R_POSINF, &v));
    s->act_rate_rad_s = v * DEG;
    double lim[4];
    const char *lk[4] = {"te_min_deg", "te_max_deg", "le_min_deg", "le_max_deg"};
    const double ld[4] = {-10, 10, -10, 10};
    for (int i = 0; i < 4; i++) {
        TRY(get_num(P, "actuator", lk[i], ld[i], R_ANY, &lim[i]));
        if (fabs(lim[i]) > 45)
            return bad(P, find(P, "actuator", lk[i]), "must be in [-45, 45]",
                       find(P, "actuator", lk[i])->val);
    }
    for (int i = 0; i < 4; i += 2)
        if (!(lim[i] < 0 && lim[i + 1] > 0)) {
            entry *e = find(P, "actuator", lk[i]);
            if (!e)
                e = find(P, "actuator", lk[i + 1]);
            return bad(P, e, "need min < 0 < max (antisymmetric deflections)", e->val);
        }
    s->te_min_rad = lim[0] * DEG;
    s->te_max_rad = lim[1] * DEG;
    s->le_min_rad = lim[2] * DEG;
    s->le_max_rad = lim[3] * DEG;
    return SAW_OK;
}

/* [linear]: the linear aerodynamic model's derivatives. */
static int parse_linear(parser *P, saw_scenario *s)
{
    int lin = s->aero == SAW_AEROMODE_LINEAR;
    TRY(get_num(P, "linear", "L_p_per_s", lin ? NAN : 0.0, R_ANY, &s->lin_Lp_per_s));
    TRY(get_num(P, "linear", "L_dte_per_s2", 0.0, R_ANY, &s->lin_Lte_per_s2));
    TRY(get_num(P, "linear", "L_dle_per_s2", 0.0, R_ANY, &s->lin_Lle_per_s2));
    if (find(P, "linear", "L_p_per_s") && !(s->lin_Lp_per_s < 0))
        return bad(P, find(P, "linear", "L_p_per_s"), "must be < 0 (roll damping)",
                   find(P, "linear", "L_p_per_s")->val);
    return SAW_OK;
}

/* [lateral]: the optional lateral-directional coupling. */
static int parse_lateral(parser *P, saw_scenario *s)
{
    TRY(get_bool(P, "lateral", "enabled", 0, &s->lat_enabled));
    TRY(get_num(P, "lateral", "L_beta_per_s2", 0.0, R_ANY, &s->L_beta_per_s2));
    TRY(get_num(P, "lateral", "L_r_per_s", 0.0, R_ANY, &s->L_r_per_s));
    TRY(get_num(P, "lateral", "N_beta_per_s2", 0.0, R_ANY, &s->N_beta_per_s2));
    TRY(get_num(P, "lateral", "N_r_per_s", 0.0, R_ANY, &s->N_r_per_s));
    TRY(get_num(P, "lateral", "N_p_per_s", 0.0, R_ANY, &s->N_p_per_s));
    TRY(get_num(P, "lateral", "Y_beta_per_s", 0.0, R_ANY, &s->Y_beta_per_s));
    TRY(get_num(P, "lateral", "ixz_over_ixx", 0.0, R_ANY, &s->ixz_over_ixx));
    return SAW_OK;
}

/* [envelope]: the flutter envelope guard. */
static int parse_envelope(parser *P, saw_scenario *s)
{
    static const char *const env_modes[] = {"warn", "strict"};
    TRY(get_num(P, "envelope", "flutter_margin", 1.15, R_GE1, &s->env_margin));
    TRY(get_choice(P, "envelope", "mode", env_modes, 2, 0, &s->env_strict));
    TRY(get_num(P, "envelope", "flutter_speed_m_s", NAN, R_POSINF, &s->env_flutter_m_s));
    return SAW_OK;
}

/* [requirements]: what tuning and validation judge. */
static int parse_requirements(parser *P, saw_scenario *s)
{
    double v;
    TRY(get_num(P, "requirements", "settling_time_s", 2.0, R_GT0, &s->req_settle_s));
    TRY(get_num(P, "requirements", "band", 0.1, R_UNIT, &s->req_band));
    TRY(get_num(P, "requirements", "overshoot", 0.2, R_GE0, &s->req_overshoot));
    TRY(get_num(P, "requirements", "deflection_max_deg", 10.0, R_GT0, &v));
    s->req_defl_max_rad = v * DEG;
    TRY(get_num(P, "requirements", "te_reversal_margin", 0.05, R_UNIT, &s->req_te_margin));
    return SAW_OK;
}

/* The sections in schema order (each reports its first bad key), then any key left
 * unused is an unknown one. */
static int parse_sections(parser *P, saw_scenario *s)
{
    static int (*const section[])(parser *, saw_scenario *) = {
        parse_sim,       parse_aircraft,   parse_trim,         parse_speed,    parse_events,
        parse_reference, parse_turbulence, parse_controller,   parse_actuator, parse_linear,
        parse_lateral,   parse_envelope,   parse_requirements,
    };
    for (size_t i = 0; i < sizeof section / sizeof section[0]; i++)
        TRY(section[i](P, s));
    /* the linear mode needs its derivatives; its lift does not depend on alpha */
    if (s->aero == SAW_AEROMODE_LINEAR && isnan(s->lin_Lp_per_s))
        return missing(P, "linear", "L_p_per_s", " (sim.aero = linear)");

    for (int i = 0; i < P->n; i++)
        if (!P->e[i].used)
            return saw_error_set(P->err, SAW_E_INVAL, "%s:%d: %s.%s: unknown key", P->name,
                                 P->e[i].line, P->e[i].sec, P->e[i].key);
    return SAW_OK;
}

/* A command-line value put in place of the file's (or added), then validated with the
 * file as a whole -- so an option can never bypass a check that the key would face. */
static int apply_override(parser *P, const saw_scenario_set *ov)
{
    if (strlen(ov->val) >= sizeof P->e[0].val)
        return saw_error_set(P->err, SAW_E_INVAL, "%s.%s: value too long", ov->sec, ov->key);
    entry *e = find(P, ov->sec, ov->key);
    if (!e) {
        if (grow(P) != SAW_OK)
            return saw_error_set(P->err, SAW_E_NOMEM, "%s: out of memory", P->name);
        e = &P->e[P->n];
        snprintf(e->sec, sizeof e->sec, "%s", ov->sec);
        snprintf(e->key, sizeof e->key, "%s", ov->key);
        index_add(P, P->n++);
    }
    e->line = -1; /* messages say "(command line)" */
    e->used = 0;
    snprintf(e->val, sizeof e->val, "%s", ov->val);
    return SAW_OK;
}

static int parse_impl(saw_scenario *out, const char *text, const char *name,
                      const saw_scenario_set *ov, int n_ov, saw_error *err)
{
    memset(out, 0, sizeof *out);
    if (!text)
        return saw_error_set(err, SAW_E_INVAL, "%s: no text", name ? name : "scenario");
    parser P = {.name = name ? name : "scenario", .err = err};
    saw_scenario *s = calloc(1, sizeof *s);
    if (!s)
        return saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", P.name);
    int rc = saw_ini_parse(text, handler, &P);
    if (P.fail)
        rc = P.fail;
    else if (rc > 0)
        rc = saw_error_set(err, SAW_E_INVAL,
                           "%s:%d: syntax error (expected [section] or key = value)", P.name, rc);
    else if (rc < 0)
        rc = saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", P.name);
    else {
        for (int i = 0; i < n_ov && rc == SAW_OK; i++)
            rc = apply_override(&P, &ov[i]);
        if (rc == SAW_OK)
            rc = parse_sections(&P, s);
    }
    if (rc == SAW_OK) {
        size_t n = strlen(text);
        s->text = malloc(n + 1);
        if (!s->text)
            rc = saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", P.name);
        else
            memcpy(s->text, text, n + 1);
        snprintf(s->path, sizeof s->path, "%s", P.name);
    }
    free(P.e);
    free(P.slot);
    if (rc == SAW_OK)
        *out = *s;
    free(s);
    return rc;
}

int saw_scenario_parse(saw_scenario *out, const char *text, const char *name, saw_error *err)
{
    return parse_impl(out, text, name, NULL, 0, err);
}

int saw_scenario_override(saw_scenario *s, const saw_scenario_set *set, int n, saw_error *err)
{
    saw_scenario t;
    int rc = parse_impl(&t, s->text, s->path, set, n, err);
    if (rc != SAW_OK)
        return rc;
    saw_scenario_free(s);
    *s = t;
    return SAW_OK;
}

int saw_scenario_load(saw_scenario *s, const char *path, saw_error *err)
{
    memset(s, 0, sizeof *s);
    char *buf = NULL;
    size_t n = 0;
    int rrc = saw_io_read(path, SAW_IO_TEXT_MAX, SAW_IO_TEXT, &buf, &n, err);
    if (rrc != SAW_OK)
        return rrc;
    saw_io_text_lines(buf, &n);
    int rc = saw_scenario_parse(s, buf, path, err);
    free(buf);
    return rc;
}

void saw_scenario_free(saw_scenario *s)
{
    if (!s)
        return;
    free(s->text);
    s->text = NULL;
}

/* ---- time functions ------------------------------------------------------------------ */

static double schedule(const saw_scenario *s, double t)
{
    if (s->n_seg == 0 || t <= 0)
        return s->v_initial_m_s;
    int lo = 0, hi = s->n_seg - 1;
    if (t >= s->seg[hi].t1_s)
        return s->seg[hi].v1_m_s;
    while (lo < hi) { /* first segment with t1 > t */
        int mid = (lo + hi) / 2;
        if (s->seg[mid].t1_s > t)
            hi = mid;
        else
            lo = mid + 1;
    }
    const saw_scn_segment *g = &s->seg[lo];
    /* the loader makes the segments contiguous and increasing: f in [0, 1) */
    assert(g->t0_s <= t && t < g->t1_s);
    double f = (t - g->t0_s) / (g->t1_s - g->t0_s);
    return g->v0_m_s + f * (g->v1_m_s - g->v0_m_s);
}

static inline __attribute__((always_inline)) double event_value(const saw_scenario *s,
                                                                const saw_scn_event *e, double t)
{
    double x = t - e->t0_s;
    if (x < 0)
        return 0;
    if (e->kind == SAW_EV_PULSE) {
        if (x >= e->duration_s)
            return 0;
        double f = 1;
        if (e->rise_s > 0) {
            if (x < e->rise_s)
                f = x / e->rise_s;
            else if (x > e->duration_s - e->rise_s)
                f = (e->duration_s - x) / e->rise_s;
        }
        return e->amp_m_s * f;
    }
    const double *lv = s->rnd_level + e->first_level;
    if (x >= e->duration_s) { /* back to 0 over rise_s */
        double last = lv[e->n_levels - 1];
        double y = x - e->duration_s;
        if (e->rise_s <= 0 || y >= e->rise_s)
            return 0;
        return e->amp_m_s * last * (1 - y / e->rise_s);
    }
    double kd = x / e->hold_s; /* bounded as a double before the conversion */
    int k = kd >= e->n_levels - 1 ? e->n_levels - 1 : kd > 0 ? (int)kd : 0;
    double y = x - k * e->hold_s, cur = lv[k], prv = k ? lv[k - 1] : 0.0;
    if (e->rise_s > 0 && y < e->rise_s)
        cur = prv + (cur - prv) * (y / e->rise_s);
    return e->amp_m_s * cur;
}

/* v + the events at t, in their order. */
static inline __attribute__((always_inline)) double plus_events(const saw_scenario *s, double t,
                                                                double v)
{
    for (int i = 0; i < s->n_event; i++)
        v += event_value(s, &s->event[i], t);
    return v;
}

double saw_scenario_speed(const saw_scenario *s, double t)
{
    return plus_events(s, t, schedule(s, t));
}

/* r + the sines active at t, in their order. */
static inline __attribute__((always_inline)) double plus_sines(const saw_scenario *s, double t,
                                                               double r)
{
    for (int i = 0; i < s->n_sine; i++) {
        const saw_scn_sine *w = &s->sine[i];
        if (t >= w->t0_s && t < w->t1_s)
            r += w->amp_rad_s * sin(2 * M_PI * (t - w->t0_s) / w->period_s);
    }
    return r;
}

double saw_scenario_ref(const saw_scenario *s, double t)
{
    double r = s->ref_initial_rad_s;
    if (s->n_level && t >= s->level[0].t0_s) {
        int lo = 0, hi = s->n_level - 1; /* last piece with t0 <= t */
        while (lo < hi) {
            int mid = (lo + hi + 1) / 2;
            if (s->level[mid].t0_s <= t)
                lo = mid;
            else
                hi = mid - 1;
        }
        const saw_scn_level *L = &s->level[lo];
        assert(L->t0_s <= t); /* the pieces are sorted by t0 */
        if (t >= L->t1_s)
            r = L->v1_rad_s;
        else
            r = L->v0_rad_s + (L->v1_rad_s - L->v0_rad_s) * (t - L->t0_s) / (L->t1_s - L->t0_s);
    }
    return plus_sines(s, t, r);
}

/* ---- the time functions along a run ------------------------------------------------ */

void saw_scenario_cursor_init(const saw_scenario *s, saw_scenario_cursor *c)
{
    /* schedule's search finds the first segment with t1 > t, and its assertion (t0 <= t)
     * holds, when the ends never decrease and each segment starts at or before the previous
     * one's end (the first at or before 0); saw_scenario_ref's finds the last piece with
     * t0 <= t, when the starts never decrease. Then a walk from any piece to the first
     * (last) one that satisfies the search's test finds the search's piece, and the
     * assertion cannot fail. The loader makes the pieces so; anything else keeps the
     * searches. Finite speeds: a hold's v0 + f (v1 - v0) is v0 + 0 (speed_at). */
    int ok = 1, pos = s->v_initial_m_s > 0;
    for (int i = 0; i < s->n_seg; i++) {
        const saw_scn_segment *g = &s->seg[i];
        ok &= isfinite(g->v0_m_s) && isfinite(g->v1_m_s);
        pos &= g->v0_m_s > 0 && g->v1_m_s > 0;
        if (i == 0)
            ok &= g->t0_s <= 0;
        else
            ok &= g->t1_s >= g[-1].t1_s && g->t0_s <= g[-1].t1_s;
    }
    for (int i = 1; i < s->n_level; i++)
        ok &= s->level[i].t0_s >= s->level[i - 1].t0_s;
    c->seg = c->level = 0;
    c->ordered = ok;
    /* Before every event's t0 each adds +0 (t - t0 < 0 exactly when t < t0), and v + 0 is v
     * for a schedule value between positive speeds (never -0): the sum need not be formed. */
    c->ev_start = INFINITY;
    for (int i = 0; i < s->n_event; i++)
        if (!(s->event[i].t0_s >= c->ev_start))
            c->ev_start = s->event[i].t0_s;
    if (!pos)
        c->ev_start = -INFINITY;
}

double saw_scenario_speed_at(const saw_scenario *s, saw_scenario_cursor *c, double t)
{
    if (!c->ordered)
        return saw_scenario_speed(s, t);
    double v;
    int last = s->n_seg - 1;
    if (s->n_seg == 0 || t <= 0)
        v = s->v_initial_m_s;
    else if (t >= s->seg[last].t1_s)
        v = s->seg[last].v1_m_s;
    else {
        int i = c->seg; /* in [0, last]: to the first segment with t1 > t (seg[last]'s is) */
        while (s->seg[i].t1_s <= t)
            i++;
        while (i > 0 && s->seg[i - 1].t1_s > t)
            i--;
        c->seg = i;
        const saw_scn_segment *g = &s->seg[i];
        if (g->v1_m_s == g->v0_m_s) /* f in [0, 1] times v1 - v0 = +0: the sum is v0 + 0 */
            v = g->v0_m_s + 0.0;
        else {
            double f = (t - g->t0_s) / (g->t1_s - g->t0_s);
            v = g->v0_m_s + f * (g->v1_m_s - g->v0_m_s);
        }
    }
    return t < c->ev_start ? v : plus_events(s, t, v);
}

double saw_scenario_ref_at(const saw_scenario *s, saw_scenario_cursor *c, double t)
{
    if (!c->ordered)
        return saw_scenario_ref(s, t);
    double r = s->ref_initial_rad_s;
    if (s->n_level && t >= s->level[0].t0_s) {
        int i = c->level, last = s->n_level - 1; /* to the last piece with t0 <= t */
        while (i < last && s->level[i + 1].t0_s <= t)
            i++;
        while (s->level[i].t0_s > t) /* stops at 0 at the latest */
            i--;
        c->level = i;
        const saw_scn_level *L = &s->level[i];
        if (t >= L->t1_s)
            r = L->v1_rad_s;
        else
            r = L->v0_rad_s + (L->v1_rad_s - L->v0_rad_s) * (t - L->t0_s) / (L->t1_s - L->t0_s);
    }
    return plus_sines(s, t, r);
}

static void range_at(const saw_scenario *s, double t, double *lo, double *hi)
{
    if (t < 0 || t > s->duration_s)
        return;
    /* both one-sided limits: events jump at some knots */
    for (int k = -1; k <= 1; k++) {
        double tt = t + k * 1e-9 * (1 + s->duration_s);
        if (tt < 0 || tt > s->duration_s)
            continue;
        double v = saw_scenario_speed(s, tt);
        if (v < *lo)
            *lo = v;
        if (v > *hi)
            *hi = v;
    }
}

void saw_scenario_speed_range(const saw_scenario *s, double *vmin, double *vmax)
{
    double lo = INFINITY, hi = -INFINITY;
    range_at(s, 0, &lo, &hi);
    range_at(s, s->duration_s, &lo, &hi);
    for (int i = 0; i < s->n_seg; i++) {
        range_at(s, s->seg[i].t0_s, &lo, &hi);
        range_at(s, s->seg[i].t1_s, &lo, &hi);
    }
    for (int i = 0; i < s->n_event; i++) {
        const saw_scn_event *e = &s->event[i];
        double t0 = e->t0_s, d = e->duration_s, r = e->rise_s;
        range_at(s, t0, &lo, &hi);
        range_at(s, t0 + r, &lo, &hi);
        range_at(s, t0 + d - r, &lo, &hi);
        range_at(s, t0 + d, &lo, &hi);
        range_at(s, t0 + d + r, &lo, &hi);
        if (e->kind == SAW_EV_RANDOM)
            for (int k = 0; k < e->n_levels; k++) {
                range_at(s, t0 + k * e->hold_s, &lo, &hi);
                range_at(s, t0 + k * e->hold_s + r, &lo, &hi);
            }
    }
    /* a segment knot combined with an event knot is covered: the sum is piecewise linear
     * with knots at the union of both sets */
    *vmin = lo;
    *vmax = hi;
}
