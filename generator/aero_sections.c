/*
 * aero_sections.c -- the section-factor cache of the aeroelastic solver: for each
 * (tef, lef) geometry a station can see, the panel sections of the geometry and of its
 * +-FLAP_H_DEG partners (the central differences of the flap sensitivities), factored once.
 * A model keeps a sorted set shared read-only by its solvers; a solver keeps a small LRU of
 * its own for the keys the model did not prepare.
 */
#include "aero_sections.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

static void entry_free(saw_aero_geometry *e)
{
    for (int k = 0; k < 5; k++) {
        saw_section_free(e->sec[k]);
        e->sec[k] = NULL;
    }
}

/* Factor the five sections of (te, le): the geometry itself and its +-h partners. The
 * panel matrices reuse the influence coefficients of the nodes a deflection leaves in place
 * (saw_section_create_reuse, bit-identical to fresh assemblies): the geometry's from the
 * model's clean one, the partners' from the geometry's own (a partner differs from it only
 * beyond one hinge). */
static int entry_make(saw_aero_geometry *e, const saw_aero_sections *set, double te, double le,
                      saw_error *err)
{
    const double dte[5] = {0, FLAP_H_DEG, -FLAP_H_DEG, 0, 0};
    const double dle[5] = {0, 0, 0, FLAP_H_DEG, -FLAP_H_DEG};
    memset(e, 0, sizeof *e);
    e->te_deg = te;
    e->le_deg = le;
    saw_section_ref *own = NULL;
    for (int k = 0; k < 5; k++) {
        saw_section_options o = *set->opt;
        o.tef_deg = te + dte[k];
        o.lef_deg = le + dle[k];
        const saw_section_ref *from = k == 0 ? set->ref0 : (own ? own : set->ref0);
        int rc = saw_section_create_reuse(&e->sec[k], set->af, &o, from,
                                          k == 0 && (te != 0.0 || le != 0.0) ? &own : NULL, err);
        if (rc != SAW_OK) {
            saw_section_ref_free(own);
            entry_free(e);
            return saw_error_prefix(err, "aero: section at tef %g deg, lef %g deg", o.tef_deg,
                                    o.lef_deg);
        }
    }
    saw_section_ref_free(own);
    return SAW_OK;
}

/* What a chain of geometries along the TE deflection (one LE deflection) hands from one
 * geometry to the next: the previous geometry (its te + h partner is this one's te - h
 * partner when the TE step is 2h) and the panel matrices of its base and LE partners, which
 * share every LE node with this geometry's. */
typedef struct chain {
    const saw_aero_geometry *g; /* previous geometry of the chain, or NULL */
    saw_section_ref *r[5];      /* its base [0] and LE partners [3], [4] (owned) */
} chain;

static void chain_free(chain *c)
{
    for (int k = 0; k < 5; k++) {
        saw_section_ref_free(c->r[k]);
        c->r[k] = NULL;
    }
    c->g = NULL;
}

/* entry_make's five sections, the next of a chain (c: the previous geometry's, updated to
 * this one's). Each matrix entry is copied from a reference whose nodes it reads are
 * bitwise this geometry's (saw_section_create_refs): the base from the previous base (the
 * same LE surface) and the clean section; the TE partners from the base (the same LE
 * surface); the LE partners from the base (the same TE surface) and the previous
 * geometry's LE partners (the same LE surface), so only the entries coupling a moved TE
 * node with a moved LE node are computed. The te - h partner is a copy of the previous
 * te + h one when their deflections are the same numbers. Every section is the one
 * saw_section_create makes, bit for bit, whatever the chain. */
static int entry_make_next(saw_aero_geometry *e, const saw_aero_sections *set, double te, double le,
                           chain *c, saw_error *err)
{
    const double dte[5] = {0, FLAP_H_DEG, -FLAP_H_DEG, 0, 0};
    const double dle[5] = {0, 0, 0, FLAP_H_DEG, -FLAP_H_DEG};
    memset(e, 0, sizeof *e);
    e->te_deg = te;
    e->le_deg = le;
    saw_section_ref *mine[5] = {NULL};
    const saw_aero_geometry *pg = c->g && c->g->le_deg == le ? c->g : NULL;
    int rc = SAW_OK;
    saw_section_options o = *set->opt;
    for (int k = 0; k < 5 && rc == SAW_OK; k++) {
        o.tef_deg = te + dte[k];
        o.lef_deg = le + dle[k];
        if (k == 2 && pg) {
            const double pte = pg->te_deg + dte[1];
            if (memcmp(&pte, &o.tef_deg, sizeof pte) == 0) {
                rc = saw_section_copy(&e->sec[k], pg->sec[1], err);
                continue;
            }
        }
        const saw_section_ref *own = mine[0] ? mine[0] : set->ref0;
        const saw_section_ref *from[2] = {NULL, NULL};
        if (k == 0)
            from[0] = pg ? c->r[0] : NULL, from[1] = set->ref0;
        else if (k <= 2)
            from[0] = own;
        else
            from[0] = own, from[1] = pg ? c->r[k] : NULL;
        /* the base's matrix when deflected (else the clean one serves), the LE partners' */
        const int keep = (k == 0 && (te != 0.0 || le != 0.0)) || k >= 3;
        rc = saw_section_create_refs(&e->sec[k], set->af, &o, from, 2, keep ? &mine[k] : NULL, err);
    }
    if (rc != SAW_OK) {
        for (int k = 0; k < 5; k++)
            saw_section_ref_free(mine[k]);
        entry_free(e);
        chain_free(c);
        return saw_error_prefix(err, "aero: section at tef %g deg, lef %g deg", o.tef_deg,
                                o.lef_deg);
    }
    chain_free(c);
    for (int k = 0; k < 5; k++)
        c->r[k] = mine[k];
    c->g = e;
    return SAW_OK;
}

static int key_cmp(double te1, double le1, double te2, double le2)
{
    if (te1 != te2)
        return te1 < te2 ? -1 : 1;
    if (le1 != le2)
        return le1 < le2 ? -1 : 1;
    return 0;
}

static int entry_ptr_cmp(const void *a, const void *b)
{
    const saw_aero_geometry *x = *(const saw_aero_geometry *const *)a;
    const saw_aero_geometry *y = *(const saw_aero_geometry *const *)b;
    return key_cmp(x->te_deg, x->le_deg, y->te_deg, y->le_deg);
}

static int key2_cmp(const void *a, const void *b)
{
    const saw_aero_key *x = a, *y = b;
    return key_cmp(x->te, x->le, y->te, y->le);
}

void saw_aero_sections_init(saw_aero_sections *set, const saw_airfoil *af,
                            const saw_section_options *opt, const saw_section_ref *ref0)
{
    memset(set, 0, sizeof *set);
    set->af = af;
    set->opt = opt;
    set->ref0 = ref0;
}

void saw_aero_sections_free(saw_aero_sections *set)
{
    for (int i = 0; i < set->n_ent; i++) {
        entry_free(set->ent[i]);
        free(set->ent[i]);
    }
    free(set->ent);
    set->ent = NULL;
    set->n_ent = set->cap_ent = 0;
}

const saw_aero_geometry *saw_aero_sections_find(const saw_aero_sections *set, double te, double le)
{
    int lo = 0, hi = set->n_ent - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        int c = key_cmp(te, le, set->ent[mid]->te_deg, set->ent[mid]->le_deg);
        if (c == 0)
            return set->ent[mid];
        if (c < 0)
            hi = mid - 1;
        else
            lo = mid + 1;
    }
    return NULL;
}

int saw_aero_sections_add(saw_aero_sections *set, double te, double le, saw_error *err)
{
    if (saw_aero_sections_find(set, te, le))
        return SAW_OK;
    if (set->n_ent == set->cap_ent) {
        int cap = set->cap_ent ? 2 * set->cap_ent : 16;
        saw_aero_geometry **p = realloc(set->ent, (size_t)cap * sizeof *p);
        if (!p)
            return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory for sections");
        set->ent = p;
        set->cap_ent = cap;
    }
    saw_aero_geometry *e = malloc(sizeof *e);
    if (!e)
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory for sections");
    int rc = entry_make(e, set, te, le, err);
    if (rc != SAW_OK) {
        free(e);
        return rc;
    }
    set->ent[set->n_ent++] = e;
    qsort(set->ent, (size_t)set->n_ent, sizeof *set->ent, entry_ptr_cmp);
    return SAW_OK;
}

/* Keys by LE deflection, then TE: the chains of entry_make_next. */
static int key_le_cmp(const void *a, const void *b)
{
    const saw_aero_key *x = a, *y = b;
    return key_cmp(x->le, x->te, y->le, y->te);
}

/* The segments of the chains (runs of one LE deflection in keys[0..nu), sorted by
 * key_le_cmp) for nth threads: runs cut into pieces of at most len keys, len chosen so that
 * a list schedule of the pieces in order (what a dynamic schedule does), each costing its
 * keys plus one for its first geometry's fuller assembly, ends soonest. seg0 gets the piece
 * starts and nu at the end; returns the piece count. The pieces do not change any section
 * (each is bitwise the fresh one): only the cost. */
static int chain_segments(const saw_aero_key *keys, int nu, int nth, int *seg0, double *load)
{
    int best_len = 1, longest = 1;
    for (int i = 0, run = 0; i < nu; i++) {
        run = i > 0 && keys[i].le == keys[i - 1].le ? run + 1 : 1;
        longest = run > longest ? run : longest;
    }
    double best = INFINITY;
    for (int len = longest; len >= 1; len--) {
        for (int t = 0; t < nth; t++)
            load[t] = 0.0;
        for (int i = 0, start = 0; i <= nu; i++) {
            if (i < nu && i > start && keys[i].le == keys[i - 1].le && i - start < len)
                continue;
            if (i > start) { /* the piece start..i goes to the first free thread */
                int t0 = 0;
                for (int t = 1; t < nth; t++)
                    t0 = load[t] < load[t0] ? t : t0;
                load[t0] += (double)(i - start) + 1.0;
            }
            start = i;
        }
        double span = 0.0;
        for (int t = 0; t < nth; t++)
            span = load[t] > span ? load[t] : span;
        if (span < best)
            best = span, best_len = len;
    }
    int ns = 0;
    for (int i = 0, start = 0; i <= nu; i++) {
        if (i < nu && i > start && keys[i].le == keys[i - 1].le && i - start < best_len)
            continue;
        if (i > start)
            seg0[ns++] = start;
        start = i;
    }
    seg0[ns] = nu;
    return ns;
}

/* The geometries are factored in parallel (OpenMP, dynamic schedule), a chain segment per
 * task; the set is only modified afterwards, by this thread. */
int saw_aero_sections_prepare(saw_aero_sections *set, saw_aero_key *keys, int nk, saw_error *err)
{
    /* the distinct keys not prepared yet, sorted by LE then TE deflection */
    int nu = 0;
    for (int i = 0; i < nk; i++)
        if (!saw_aero_sections_find(set, keys[i].te, keys[i].le))
            keys[nu++] = keys[i];
    qsort(keys, (size_t)nu, sizeof *keys, key_le_cmp);
    nk = nu;
    nu = 0;
    for (int i = 0; i < nk; i++)
        if (nu == 0 || key2_cmp(&keys[nu - 1], &keys[i]) != 0)
            keys[nu++] = keys[i];
    if (nu == 0)
        return SAW_OK;
#ifdef _OPENMP
    const int nth = omp_get_max_threads();
#else
    const int nth = 1;
#endif
    saw_aero_geometry **made = calloc((size_t)nu, sizeof *made);
    saw_error *errs = calloc((size_t)nu, sizeof *errs);
    int *rcs = calloc((size_t)nu, sizeof *rcs);
    int *seg0 = malloc(((size_t)nu + 1) * sizeof *seg0);
    double *load = malloc((size_t)nth * sizeof *load);
    saw_aero_geometry **grown = NULL;
    int rc = SAW_OK;
    if (!made || !errs || !rcs || !seg0 || !load) {
        rc = saw_error_set(err, SAW_E_NOMEM, "aero prepare: out of memory");
        goto out;
    }
    const int ns = chain_segments(keys, nu, nth, seg0, load);
#pragma omp parallel for schedule(dynamic)
    for (int sg = 0; sg < ns; sg++) {
        chain c = {0};
        for (int i = seg0[sg]; i < seg0[sg + 1]; i++) {
            saw_aero_geometry *e = malloc(sizeof *e);
            if (!e) {
                rcs[i] = saw_error_set(&errs[i], SAW_E_NOMEM, "aero prepare: out of memory");
                break;
            }
            rcs[i] = entry_make_next(e, set, keys[i].te, keys[i].le, &c, &errs[i]);
            if (rcs[i] != SAW_OK) {
                free(e);
                break; /* the segment's later keys: only a lower key's failure is reported */
            }
            made[i] = e;
        }
        chain_free(&c);
    }
    /* the first failure in (te, le) order, as if every key had been tried: a segment stops at
     * its first failure, and its later keys lie above it in te */
    int bad = -1;
    for (int i = 0; i < nu; i++)
        if (rcs[i] != SAW_OK &&
            (bad < 0 || key_cmp(keys[i].te, keys[i].le, keys[bad].te, keys[bad].le) < 0))
            bad = i;
    if (bad >= 0) {
        rc = rcs[bad];
        if (err)
            *err = errs[bad];
        goto out;
    }
    if (set->n_ent + nu > set->cap_ent) {
        const int cap = 2 * (set->n_ent + nu);
        grown = realloc(set->ent, (size_t)cap * sizeof *grown);
        if (!grown) {
            rc = saw_error_set(err, SAW_E_NOMEM, "aero prepare: out of memory");
            goto out;
        }
        set->ent = grown;
        set->cap_ent = cap;
    }
    for (int i = 0; i < nu; i++) {
        set->ent[set->n_ent++] = made[i];
        made[i] = NULL; /* owned by the set now */
    }
    qsort(set->ent, (size_t)set->n_ent, sizeof *set->ent, entry_ptr_cmp);
out:
    for (int i = 0; made && i < nu; i++)
        if (made[i]) {
            entry_free(made[i]);
            free(made[i]);
        }
    free(made);
    free(errs);
    free(rcs);
    free(seg0);
    free(load);
    return rc;
}

void saw_aero_lru_free(saw_aero_lru *lru)
{
    for (int i = 0; i < lru->ncache; i++)
        entry_free(&lru->cache[i]);
    lru->ncache = 0;
}

int saw_aero_lru_get(saw_aero_lru *lru, const saw_aero_sections *set, double te, double le,
                     const saw_aero_geometry **out, saw_error *err)
{
    const saw_aero_geometry *e = saw_aero_sections_find(set, te, le);
    if (e) {
        *out = e;
        return SAW_OK;
    }
    for (int i = 0; i < lru->ncache; i++)
        if (lru->cache[i].te_deg == te && lru->cache[i].le_deg == le) {
            lru->cache[i].stamp = lru->clock;
            *out = &lru->cache[i];
            return SAW_OK;
        }
    int slot;
    if (lru->ncache < SAW_AERO_LRU_SIZE) {
        slot = lru->ncache;
    } else {
        slot = -1;
        for (int i = 0; i < SAW_AERO_LRU_SIZE; i++)
            if (lru->cache[i].stamp < lru->clock &&
                (slot < 0 || lru->cache[i].stamp < lru->cache[slot].stamp))
                slot = i;
        assert(slot >= 0); /* a solve uses at most 3 flapped keys < SAW_AERO_LRU_SIZE */
        entry_free(&lru->cache[slot]);
    }
    saw_aero_geometry tmp;
    int rc = entry_make(&tmp, set, te, le, err);
    if (rc != SAW_OK)
        return rc;
    tmp.stamp = lru->clock;
    lru->cache[slot] = tmp;
    if (slot == lru->ncache)
        lru->ncache++;
    *out = &lru->cache[slot];
    return SAW_OK;
}
