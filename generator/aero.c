/*
 * aero.c -- the nonlinear static aeroelastic solver of the swept semi-wing (paper eqs.
 * (2)-(3), docs/aeroelastic.md §1); the formulation is written out in docs/aeroelastic.md.
 *
 * Loads, per beam e (station = the beam's mid-point, s_e along the EA, arm y_e = s_e cos L,
 * undeformed):
 *   w'_e  = 1.5 (w2 - w1)/l - (w1' + w2')/4                  Hermite slope at the middle
 *   th_e  = (th1 + th2)/2 + (K/GJ) [(w1' + w2')/2 - w'_e]     exact element twist (bubble)
 *   phi_e = atan(w'_e),  cphi_e = cos(phi_e) = 1/sqrt(1 + w'_e^2)   local dihedral
 *   alpha_n = cphi (alpha + p y/V + wg/V)/cos L + th - w' tan L       simple sweep theory
 *   N = q_n c_n Cl(alpha_n),  t = q_n c_n^2 Cm_ea(alpha_n),  q_n = q cos^2 L, c_n = c cos L
 *   M = sum (N cphi y + t cphi sin L) l_e,  pitch = sum (t cphi cos L - N cphi s sin L) l_e
 * N acts normal to the deformed EA (a follower force: the section tilts with the local
 * slope), so the beam's transverse load is N and its vertical component N cphi (paper
 * eq. (3)'s geometric nonlinearity); the vertical inflow (rigid angle, roll rate, gust) is
 * projected on the normal of the tilted section, hence the cphi in alpha_n. Both are
 * differentiated exactly in the tangent.
 *
 * Solve R(d) = K d - F(d) = 0 (eq. (2)) by Newton with T = K - dF/dd, band LU (saw/band.h,
 * LAPACK's dgbtf2 written out), or by the paper's fixed point K d_{j+1} = F(d_j) (eq. (3)) with the
 * beam's Cholesky. Divergence: det T <= 0 at the solution (an odd number of real eigenvalues of T
 * crossed zero; the first crossing is static divergence). Sensitivities dd/dx = T^-1 dF/dx.
 */
#include "saw/aero.h"
#include "saw/band.h"
#include "aero_sections.h"
#include "aero_vlm.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__SSE2__)
#include <emmintrin.h> /* SSE2: the x86-64 baseline */
#endif

#include "saw/beam.h"
#include "saw/section.h"

#include "saw/units.h" /* DEG */

/* Each beam couples the 6 dofs of its two nodes, so K and the aerodynamic tangent are
 * banded with 5 sub- and super-diagonals: LU in LAPACK band storage (saw_band_factor) costs
 * ~n kl (kl+ku) flops instead of 2n^3/3 and is what keeps a solve at tens of us. Storage:
 * A(i, j) at AB[(KL + KU + i - j) + j BAND_LD], BAND_LD = 2 KL + KU + 1 (room for fill-in). */
#define BAND_KL 5
#define BAND_KU 5
#define BAND_LD (2 * BAND_KL + BAND_KU + 1)

static inline size_t band(int i, int j)
{
    return (size_t)(BAND_KL + BAND_KU + i - j) + (size_t)j * BAND_LD;
}

struct saw_aero_model {
    saw_wing wing; /* copy (text duplicated) */
    saw_beam *beam;
    int n, ndof;
    double l_e; /* [m] beam length along the EA */
    double cosL, sinL, tanL;
    double *s_m, *y_m, *c_n; /* [m] station arc length, spanwise arm, normal chord (n) */
    double *fq, *ft;         /* consistent nodal loads of unit q [N/m] and t [N m/m], 6 per beam */
    int *gd;     /* global dof of local dof k of beam e (-1 = clamped root), 6 per beam */
    double *kg;  /* [-] K/GJ per beam (twist bubble) */
    double *dth; /* d theta / du at the station, 6 per beam (constant: formed once) */
    unsigned char *in_te, *in_le;
    const double *Kmat; /* beam stiffness ndof x ndof (dense, column-major) */
    double *Kband;      /* the same in LAPACK band storage, BAND_LD x ndof (see band()) */
    saw_airfoil af;     /* base airfoil (read only) */
    saw_section_options opt;
    saw_section_ref *ref0;      /* the clean section's nodes and panel matrix, for reuse */
    saw_aero_sections sections; /* prepared geometries (aero_sections.c) */
    /* SAW_AERO_MODEL_VLM: the section circulations are unknowns too (docs/theory.md §3.1) */
    int ng;           /* their number: n with the lattice, 0 for strip theory */
    saw_aero_vlm lat; /* the condensed lattice */
    double *h;        /* [m] cbar cos^2 L / 2 per section: Gbar = h cl at the solution */
};

/* The coupled (beam, circulation) Newton system of docs/theory.md §3.1, solved by the
 * Schur complement on the circulations: T = [A B; C E] with A = K - dF/dd the band tangent
 * at fixed G. Only with the lattice (ng > 0). */
typedef struct vlm_work {
    const double *Dm;     /* the induction in use: alpha_i = Dm G + c0 */
    const double *DmT;    /* the same by rows, padded (saw_aero_vlm's DsT / DaT) */
    double *c0;           /* [rad] (Ds - Da) G0: the symmetric base state's part */
    double *dc0;          /* [1/rad] d c0 / d alpha */
    double *RG;           /* [m] circulation residual G - h cl */
    double *X;            /* A^-1 B, nd x ng by rows, padded: X[i np + f] */
    double *S;            /* E - C A^-1 B, LU-factored, ng x ng */
    int *piv;             /* its pivots */
    double *dc0V;         /* [s/m] d c0 / d V (the base state's own speed dependence) */
    double *BG;           /* circulation columns of the sensitivities, ng x 5 */
    double *gGl, *gGM;    /* d lift / d G, d M / d G */
    double *dG_alpha;     /* d G / d alpha of the last solve */
    double *dG_V;         /* d G / d V of the last solve (the base state keeps it) */
    double *cache;        /* base states: BASE_SLOTS x (3 key + 1 status + nd + 3 ng) */
    unsigned long *stamp; /* last use of each slot */
    unsigned long clock;
} vlm_work;

/* Base states kept per workspace: a 4-way set-associative cache on the key's bits, least
 * recently used out; 2048 slots hold the default grid's 615 (alpha, V) pairs many times. */
#define BASE_WAYS  4
#define BASE_SETS  512
#define BASE_SLOTS (BASE_WAYS * BASE_SETS)
/* Step halvings allowed per Newton step of the coupled system. */
#define MAX_BACKTRACKS 8

/* Converged solutions the predictor keeps: two, so that a warm start survives one other
 * solve in between (the other wing of a direct simulation, a check solve). */
#define PRED_SLOTS 2

struct saw_aero_solver {
    const saw_aero_model *m;
    int n, ndof;
    double *d, *F, *R, *T, *rhs, *glift, *gM, *dsave, *hist;
    int *ipiv;
    int nhist;
    /* per station, from the last load evaluation */
    double *alpha_n, *cl, *cm, *cla, *cma, *wp, *th, *cphi, *dadwp, *Nn;
    double *ca, *sa; /* cos and sin of alpha_n: the flap sections' sensitivities use them */
    const saw_aero_geometry **sec; /* geometry of each station */
    saw_aero_lru lru;              /* geometries the model did not prepare (aero_sections.c) */
    int timing;
    saw_aero_timing tm;
    int have_state;
    saw_aero_point pt; /* last point solved */
    double q_n;        /* [Pa] last normal dynamic pressure */
    double *ai;        /* [rad] induced angle per station (zero for strip theory) */
    vlm_work vw;       /* the coupled solve's arrays (vlm only) */
    /* The last PRED_SLOTS converged solutions (Newton) with their tangent along speed
     * dd/dV = T^-1 dF/dV, a by-product of the sensitivities' solve: a warm start that is
     * bitwise one of them is extrapolated along it (see solve_core). With the lattice the
     * unknowns are (d, G) and only the increments' solves are kept: a base state, solved
     * from rest when its cache misses, must neither read nor replace them, or a line's
     * start would depend on which base states the thread had already cached. */
    struct pred_slot {
        int used, curved;
        saw_aero_point pt;
        double *d, *ddV, *c; /* nd + ng each; c: the second-order term, when curved */
    } pred[PRED_SLOTS];
    int keep_pred; /* this solve stores its solution in a slot (not a base state's) */
    int try_pred;  /* its start d0 is the caller's, which may be a slot's solution */
    const struct pred_slot *from; /* the slot the current solve started from, or NULL */
    int pred_next;
};

const char *saw_aero_status_name(int status)
{
    switch (status) {
    case SAW_AERO_CONVERGED:
        return "converged";
    case SAW_AERO_NOT_CONVERGED:
        return "not converged";
    case SAW_AERO_DIVERGED:
        return "diverged";
    case SAW_AERO_STALLED:
        return "stalled";
    default:
        return "unknown";
    }
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---------------------------------------------------------------- section geometries */

/* The (te, le) keys a station of the wing uses under surface deflections (tef, lef). */
static void station_key(const saw_aero_model *m, int e, double tef, double lef, double *te,
                        double *le)
{
    *te = m->in_te[e] ? tef : 0.0;
    *le = m->in_le[e] ? lef : 0.0;
}

/* ---------------------------------------------------------------- model */

void saw_aero_model_free(saw_aero_model *m)
{
    if (!m)
        return;
    saw_aero_sections_free(&m->sections);
    saw_aero_vlm_free(&m->lat);
    free(m->h);
    saw_section_ref_free(m->ref0);
    saw_beam_free(m->beam);
    saw_airfoil_free(&m->af);
    free(m->s_m);
    free(m->y_m);
    free(m->c_n);
    free(m->fq);
    free(m->ft);
    free(m->gd);
    free(m->kg);
    free(m->dth);
    free(m->in_te);
    free(m->in_le);
    free(m->Kband);
    free(m->wing.text);
    free(m);
}

/* The planform's ranges, checked before anything is made. */
static int check_planform(const saw_wing *wing, saw_error *err)
{
    const int n = wing->n_sections;
    if (n < 1 || n > SAW_CONFIG_MAX_SECTIONS)
        return saw_error_set(err, SAW_E_INVAL, "aero: n_sections must be 1..%d, got %d",
                             SAW_CONFIG_MAX_SECTIONS, n);
    if (!(fabs(wing->sweep_deg) < 80.0) || !(wing->semi_span_m > 0) || !(wing->root_chord_m > 0) ||
        !(wing->tip_chord_m > 0) || !(wing->rho_kg_m3 > 0) || !(wing->ea_xc > 0 && wing->ea_xc < 1))
        return saw_error_set(
            err, SAW_E_INVAL,
            "aero: planform out of range (|sweep| < 80 deg, spans, chords, rho > 0, "
            "0 < ea_xc < 1)");
    return SAW_OK;
}

/* The beam's stiffness in LAPACK band storage. */
static int band_stiffness(saw_aero_model *m, saw_error *err)
{
    m->ndof = saw_beam_ndof(m->beam);
    m->Kmat = saw_beam_stiffness(m->beam);
    m->Kband = calloc((size_t)BAND_LD * (size_t)m->ndof, sizeof(double));
    if (!m->Kband)
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    for (int j = 0; j < m->ndof; j++)
        for (int i = j - BAND_KU; i <= j + BAND_KL; i++)
            if (i >= 0 && i < m->ndof)
                m->Kband[band(i, j)] = m->Kmat[i + (size_t)j * m->ndof];
#ifndef NDEBUG
    /* the element connectivity makes K banded: nothing outside |i - j| <= 5 */
    for (int j = 0; j < m->ndof; j++)
        for (int i = 0; i < m->ndof; i++)
            assert(abs(i - j) <= BAND_KL || m->Kmat[i + (size_t)j * m->ndof] == 0.0);
#endif
    return SAW_OK;
}

/* Station e's dof map and its unit consistent loads from the beam itself, so that the loads
 * are exactly the beam module's work-equivalent ones (including the coupling bubble); tmp:
 * ndof scratch. */
static void element_loads(saw_aero_model *m, int e, double *tmp)
{
    for (int k = 0; k < 6; k++) {
        const int node = e + k / 3;
        m->gd[6 * e + k] = node == 0 ? -1 : 3 * (node - 1) + k % 3;
    }
    for (int pass = 0; pass < 2; pass++) {
        memset(tmp, 0, (size_t)m->ndof * sizeof(double));
        saw_beam_add_uniform_load(m->beam, e, pass == 0 ? 1.0 : 0.0, pass == 0 ? 0.0 : 1.0, tmp);
        for (int k = 0; k < 6; k++) {
            const int g = m->gd[6 * e + k];
            (pass == 0 ? m->fq : m->ft)[6 * e + k] = g >= 0 ? tmp[g] : 0.0;
        }
    }
}

/* The n strip stations at the beams' midpoints (equal beams), their geometry, surfaces and
 * unit loads. Root-node loads are reacted by the clamp; the root beam's root entries are
 * zero. */
static int stations(saw_aero_model *m, const saw_wing *wing, int n, saw_error *err)
{
    const double *node_s = saw_beam_node_s(m->beam);
    m->l_e = node_s[1] - node_s[0];
    m->s_m = calloc((size_t)n, sizeof(double));
    m->y_m = calloc((size_t)n, sizeof(double));
    m->c_n = calloc((size_t)n, sizeof(double));
    m->fq = calloc((size_t)n * 6, sizeof(double));
    m->ft = calloc((size_t)n * 6, sizeof(double));
    m->gd = calloc((size_t)n * 6, sizeof(int));
    m->kg = calloc((size_t)n, sizeof(double));
    m->dth = calloc((size_t)n * 6, sizeof(double));
    m->in_te = calloc((size_t)n, 1);
    m->in_le = calloc((size_t)n, 1);
    double *tmp = calloc((size_t)m->ndof, sizeof(double));
    if (!m->s_m || !m->y_m || !m->c_n || !m->fq || !m->ft || !m->gd || !m->kg || !m->dth ||
        !m->in_te || !m->in_le || !tmp) {
        free(tmp);
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    }
    const double ea_len = node_s[n];
    for (int e = 0; e < n; e++) {
        const double le = node_s[e + 1] - node_s[e];
        if (fabs(le - m->l_e) > 1e-9 * ea_len) {
            free(tmp);
            return saw_error_set(err, SAW_E_INVAL, "aero: beams must have equal lengths");
        }
        m->s_m[e] = 0.5 * (node_s[e] + node_s[e + 1]);
        m->y_m[e] = m->s_m[e] * m->cosL;
        m->c_n[e] = saw_config_chord_at(wing, m->s_m[e] / ea_len) * m->cosL;
        m->kg[e] = wing->K[e] / wing->GJ[e];
        const double kg = m->kg[e], l = m->l_e;
        const double dwp[6] = {-1.5 / l, -0.25, 0.0, 1.5 / l, -0.25, 0.0};
        for (int k = 0; k < 6; k++)
            m->dth[6 * e + k] =
                (k == 2 || k == 5 ? 0.5 : 0.0) + (k == 1 || k == 4 ? 0.5 * kg : 0.0) - kg * dwp[k];
        m->in_te[e] = e >= wing->te_first && e <= wing->te_last;
        m->in_le[e] = e >= wing->le_first && e <= wing->le_last;
        element_loads(m, e, tmp);
    }
    free(tmp);
    return SAW_OK;
}

/* The airfoil, the section options from the wing, the clean reference section and the
 * section cache holding it (used by every unflapped station). */
static int sections_setup(saw_aero_model *m, const saw_wing *wing, saw_error *err)
{
    int rc = saw_airfoil_load(&m->af, wing->airfoil, err);
    if (rc != SAW_OK) {
        saw_error_prefix(err, "aero: airfoil '%s'", wing->airfoil);
        return rc;
    }
    saw_section_options_default(&m->opt);
    m->opt.panels = wing->panels;
    m->opt.te_hinge_xc = wing->te_hinge_xc;
    m->opt.le_hinge_xc = wing->le_hinge_xc;
    _Static_assert((int)SAW_SECTION_SMOOTH == (int)SAW_SHAPE_SMOOTH &&
                       (int)SAW_SECTION_HINGED == (int)SAW_SHAPE_HINGED,
                   "the config's surface shapes pass to the sections unconverted");
    m->opt.te_shape = wing->te_shape;
    m->opt.le_shape = wing->le_shape;
    rc = saw_section_ref_create(&m->ref0, &m->af, &m->opt, NULL, err);
    if (rc != SAW_OK) {
        saw_error_prefix(err, "aero: clean section");
        return rc;
    }
    saw_aero_sections_init(&m->sections, &m->af, &m->opt, m->ref0);
    return saw_aero_sections_add(&m->sections, 0.0, 0.0, err);
}

/* The condensed lattice and the circulation scale of each section (vlm only). */
static int lattice_setup(saw_aero_model *m, const saw_wing *wing, saw_error *err)
{
    if (wing->aero_model != SAW_AERO_MODEL_VLM)
        return SAW_OK;
    if (wing->method == SAW_METHOD_FIXED_POINT)
        return saw_error_set(err, SAW_E_INVAL,
                             "aero: aerodynamics.model = vlm needs solver.method = newton");
    int rc = saw_aero_vlm_create(&m->lat, wing, err);
    if (rc != SAW_OK)
        return rc;
    m->ng = m->n;
    if (!(m->h = malloc((size_t)m->n * sizeof(double))))
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    for (int e = 0; e < m->n; e++)
        m->h[e] = 0.5 * m->lat.cbar[e] * m->cosL * m->cosL;
    return SAW_OK;
}

int saw_aero_model_create(saw_aero_model **out, const saw_wing *wing, saw_error *err)
{
    if (!out || !wing)
        return saw_error_set(err, SAW_E_INVAL, "aero: model needs a wing");
    *out = NULL;
    int rc = check_planform(wing, err);
    if (rc != SAW_OK)
        return rc;
    saw_aero_model *m = calloc(1, sizeof *m);
    if (!m)
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    m->wing = *wing;
    m->wing.text = NULL;
    if (wing->text && !(m->wing.text = strdup(wing->text))) {
        free(m);
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    }
    m->n = wing->n_sections;
    const double L = wing->sweep_deg * DEG;
    m->cosL = cos(L);
    m->sinL = sin(L);
    m->tanL = tan(L);
    if ((rc = saw_beam_create_from_wing(&m->beam, wing, err)) != SAW_OK ||
        (rc = band_stiffness(m, err)) != SAW_OK || (rc = stations(m, wing, m->n, err)) != SAW_OK ||
        (rc = sections_setup(m, wing, err)) != SAW_OK ||
        (rc = lattice_setup(m, wing, err)) != SAW_OK) {
        saw_aero_model_free(m);
        return rc;
    }
    *out = m;
    return SAW_OK;
}

int saw_aero_model_ndof(const saw_aero_model *m)
{
    return m->ndof + m->ng;
}

/* The station keys of all pairs; the cache factors the new ones (in parallel). */
int saw_aero_model_prepare(saw_aero_model *m, int n, const double *tef_deg, const double *lef_deg,
                           saw_error *err)
{
    if (!m || n < 0 || (n > 0 && (!tef_deg || !lef_deg)))
        return saw_error_set(err, SAW_E_INVAL, "aero prepare: bad arguments");
    for (int i = 0; i < n; i++)
        if (!isfinite(tef_deg[i]) || !isfinite(lef_deg[i]))
            return saw_error_set(err, SAW_E_DOMAIN, "aero prepare: pair %d is not finite", i);
    saw_aero_key *keys = malloc(((size_t)n * (size_t)m->n + 1) * sizeof *keys);
    if (!keys)
        return saw_error_set(err, SAW_E_NOMEM, "aero prepare: out of memory");
    int nk = 0;
    for (int i = 0; i < n; i++)
        for (int e = 0; e < m->n; e++, nk++)
            station_key(m, e, tef_deg[i], lef_deg[i], &keys[nk].te, &keys[nk].le);
    int rc = saw_aero_sections_prepare(&m->sections, keys, nk, err);
    free(keys);
    return rc;
}

/* ---------------------------------------------------------------- workspace */

/* The coupled solve's arrays, in two blocks. */
static int vlm_work_alloc(vlm_work *w, size_t nd, size_t ng)
{
    const size_t np = (ng + 3) / 4 * 4;
    const size_t total = 2 * ng + ng + nd * np + ng * ng + 5 * ng + 2 * ng + 2 * ng + ng;
    w->c0 = calloc(total, sizeof(double));
    w->piv = calloc(ng, sizeof *w->piv);
    w->cache = malloc((size_t)BASE_SLOTS * (4 + nd + 3 * ng) * sizeof(double));
    w->stamp = calloc(BASE_SLOTS, sizeof *w->stamp);
    if (!w->c0 || !w->piv || !w->cache || !w->stamp)
        return SAW_E_NOMEM;
    double *p = w->c0 + ng;
    w->dc0 = p, p += ng;
    w->RG = p, p += ng;
    w->X = p, p += nd * np;
    w->S = p, p += ng * ng;
    w->BG = p, p += 5 * ng;
    w->gGl = p, p += ng;
    w->gGM = p, p += ng;
    w->dG_alpha = p, p += ng;
    w->dG_V = p, p += ng;
    w->dc0V = p, p += ng;
    assert(p == w->c0 + total);
    /* an empty slot: a NaN key matches no point */
    for (size_t i = 0; i < BASE_SLOTS; i++)
        w->cache[i * (4 + nd + 3 * ng)] = NAN;
    return SAW_OK;
}

void saw_aero_solver_free(saw_aero_solver *s)
{
    if (!s)
        return;
    saw_aero_lru_free(&s->lru);
    free(s->vw.c0);
    free(s->vw.piv);
    free(s->vw.cache);
    free(s->vw.stamp);
    free(s->d);
    free(s->ipiv);
    free(s->sec);
    free(s);
}

int saw_aero_solver_create(saw_aero_solver **out, const saw_aero_model *m, saw_error *err)
{
    if (!out || !m)
        return saw_error_set(err, SAW_E_INVAL, "aero: solver needs a model");
    *out = NULL;
    saw_aero_solver *s = calloc(1, sizeof *s);
    if (!s)
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    s->m = m;
    s->n = m->n;
    s->ndof = m->ndof;
    const size_t nd = (size_t)m->ndof, ns = (size_t)m->n;
    s->nhist = 0;
    const size_t nh = (size_t)(m->wing.max_iter > 0 ? m->wing.max_iter : 1) + 2;
    /* One block: d (nd + ng) F R dsave glift gM (5 nd) + T (band) + rhs (5 nd) + hist + 13
     * station arrays + the predictor's slots. */
    const size_t ng = (size_t)m->ng;
    const size_t total =
        6 * nd + ng + BAND_LD * nd + 5 * nd + nh + 13 * ns + 3 * PRED_SLOTS * (nd + ng);
    s->d = calloc(total, sizeof(double));
    s->ipiv = calloc(nd, sizeof(int));
    s->sec = calloc(ns, sizeof *s->sec);
    if (!s->d || !s->ipiv || !s->sec) {
        saw_aero_solver_free(s);
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    }
    double *p = s->d + nd + ng;
    s->F = p, p += nd;
    s->R = p, p += nd;
    s->dsave = p, p += nd;
    s->glift = p, p += nd;
    s->gM = p, p += nd;
    s->T = p, p += BAND_LD * nd;
    s->rhs = p, p += 5 * nd;
    s->hist = p, p += nh;
    s->alpha_n = p, p += ns;
    s->cl = p, p += ns;
    s->cm = p, p += ns;
    s->cla = p, p += ns;
    s->cma = p, p += ns;
    s->wp = p, p += ns;
    s->th = p, p += ns;
    s->cphi = p, p += ns;
    s->dadwp = p, p += ns;
    s->Nn = p, p += ns;
    s->ai = p, p += ns;
    s->ca = p, p += ns;
    s->sa = p, p += ns;
    for (int k = 0; k < PRED_SLOTS; k++) {
        s->pred[k].d = p, p += nd + ng;
        s->pred[k].ddV = p, p += nd + ng;
        s->pred[k].c = p, p += nd + ng;
    }
    assert(p == s->d + total);
    if (ng > 0 && vlm_work_alloc(&s->vw, nd, ng) != SAW_OK) {
        saw_aero_solver_free(s);
        return saw_error_set(err, SAW_E_NOMEM, "aero: out of memory");
    }
    *out = s;
    return SAW_OK;
}

/* ---------------------------------------------------------------- loads and tangent */

/* Local dofs of beam e from d (zero for the clamped root). */
static inline void local_dofs(const saw_aero_model *m, int e, const double *d, double u[6])
{
    if (e > 0) { /* dofs 3 (e - 1) .. 3 e + 2, in order (element_loads) */
        for (int k = 0; k < 6; k++)
            u[k] = d[3 * (e - 1) + k];
        return;
    }
    for (int k = 0; k < 6; k++) {
        const int g = m->gd[6 * e + k];
        u[k] = g >= 0 ? d[g] : 0.0;
    }
}

/* x[k] += a fq[k] + b ft[k], k < 6: an interior beam's consistent loads into its six
 * contiguous dofs (as three SSE2 pairs: the same operations per element). */
static inline void add_loads(double *x, double a, const double *fq, double b, const double *ft)
{
#if defined(__SSE2__)
    const __m128d va = _mm_set1_pd(a), vb = _mm_set1_pd(b);
    for (int k = 0; k < 6; k += 2) {
        const __m128d f =
            _mm_add_pd(_mm_mul_pd(va, _mm_loadu_pd(fq + k)), _mm_mul_pd(vb, _mm_loadu_pd(ft + k)));
        _mm_storeu_pd(x + k, _mm_add_pd(_mm_loadu_pd(x + k), f));
    }
#else
    for (int k = 0; k < 6; k++)
        x[k] += a * fq[k] + b * ft[k];
#endif
}

/* Outputs of one load evaluation. */
typedef struct loads_out {
    double lift, M, pitch; /* [N], [N m], [N m] */
} loads_out;

/* T(g0 + i, g0 + j) -= u[i] b[j] for k0 <= i, j < 6 (a beam's aerodynamic tangent). */
static inline void tangent_block(double *T, int g0, int k0, const double u[6], const double b[6])
{
#if defined(__SSE2__)
    if (k0 == 0) {
        /* the full block: each column's six entries as three pairs (the same c - u b_j) */
        const __m128d u01 = _mm_loadu_pd(u), u23 = _mm_loadu_pd(u + 2), u45 = _mm_loadu_pd(u + 4);
        for (int j = 0; j < 6; j++) {
            double *c = T + band(g0 + j, g0 + j) - j;
            const __m128d bj = _mm_set1_pd(b[j]);
            _mm_storeu_pd(c, _mm_sub_pd(_mm_loadu_pd(c), _mm_mul_pd(u01, bj)));
            _mm_storeu_pd(c + 2, _mm_sub_pd(_mm_loadu_pd(c + 2), _mm_mul_pd(u23, bj)));
            _mm_storeu_pd(c + 4, _mm_sub_pd(_mm_loadu_pd(c + 4), _mm_mul_pd(u45, bj)));
        }
        return;
    }
#endif
    for (int j = k0; j < 6; j++) {
        double *c = T + band(g0 + j, g0 + j) - j; /* c[i] = T(g0 + i, g0 + j) */
        const double bj = b[j];
        for (int i = k0; i < 6; i++)
            c[i] -= u[i] * bj;
    }
}

/* Evaluate F(d) (into s->F), the station state, lift/M/pitch and, when tangent != 0, the
 * tangent T = K - dF/dd (into s->T). The output gradients are output_gradients'. */
static void eval_loads(saw_aero_solver *s, const saw_aero_point *pt, const double *d, int tangent,
                       loads_out *o)
{
    const saw_aero_model *m = s->m;
    const int nd = s->ndof;
    const double V = pt->speed_m_s, qn = s->q_n;
    const double xref = m->wing.ea_xc, le = m->l_e;
    const double alpha = pt->alpha_deg * DEG;
    double t0 = s->timing ? now_s() : 0.0, tsec = 0.0;
    memset(s->F, 0, (size_t)nd * sizeof(double));
    if (tangent)
        memcpy(s->T, m->Kband, (size_t)BAND_LD * (size_t)nd * sizeof(double));
    o->lift = o->M = o->pitch = 0.0;
    /* d(w')/du and d(theta)/du at the station (file header). */
    const double dwp[6] = {-1.5 / le, -0.25, 0.0, 1.5 / le, -0.25, 0.0};
    /* Two passes: the stations' kinematics and section loads first (kept in the solver's
     * station arrays), then the assembly. The operations are those of one pass; the split
     * only lets the optional timing read the clock twice per evaluation rather than twice
     * per station (at ~25 ns a read, the per-station reads had cost a third of the
     * "assembly" they were timing). */
    double ts = s->timing ? now_s() : 0.0;
    for (int e = 0; e < s->n; e++) {
        double u[6];
        local_dofs(m, e, d, u);
        const double kg = m->kg[e];
        double wp = 0.0;
        for (int k = 0; k < 6; k++)
            wp += dwp[k] * u[k];
        const double th = 0.5 * (u[2] + u[5]) + kg * (0.5 * (u[1] + u[4]) - wp);
        const double cphi = 1.0 / sqrt(1.0 + wp * wp);
        const double dcphi = -wp * cphi * cphi * cphi; /* d cphi / d w' */
        const double y = m->y_m[e];
        const double inflow = (alpha + pt->p_rad_s * y / V + pt->wg_m_s / V - s->ai[e]) / m->cosL;
        const double an = cphi * inflow + th - wp * m->tanL;
        const double dadwp = dcphi * inflow - m->tanL;
        saw_section_coef c;
        const double ca = cos(an), sa = sin(an);
        s->ca[e] = ca;
        s->sa[e] = sa;
        saw_section_eval_cs(s->sec[e]->sec[0], ca, sa, xref, &c);
        s->cl[e] = c.cl;
        s->cm[e] = c.cm_ref;
        s->cla[e] = c.cl_a;
        s->cma[e] = c.cm_ref_a;
        s->alpha_n[e] = an;
        s->wp[e] = wp;
        s->th[e] = th;
        s->cphi[e] = cphi;
        s->dadwp[e] = dadwp;
    }
    if (s->timing)
        tsec = now_s() - ts;
    for (int e = 0; e < s->n; e++) {
        const double cl = s->cl[e], cm = s->cm[e], cla = s->cla[e], cma = s->cma[e];
        const double cphi = s->cphi[e], dadwp = s->dadwp[e];
        const double y = m->y_m[e];
        const double cn = m->c_n[e];
        const double N = qn * cn * cl, t = qn * cn * cn * cm;
        s->Nn[e] = N;
        const double *fq = m->fq + 6 * e, *ft = m->ft + 6 * e;
        const int *gd = m->gd + 6 * e;
        /* beam e > 0 holds dofs 3 (e - 1) .. 3 e + 2, in order (element_loads) */
        if (e > 0)
            add_loads(s->F + 3 * (e - 1), N, fq, t, ft);
        else
            for (int k = 0; k < 6; k++)
                if (gd[k] >= 0)
                    s->F[gd[k]] += N * fq[k] + t * ft[k];
        /* Body-axis projections (docs/aeroelastic.md §1.4): the force N cphi up at the
         * station (x, y) = (-s sinL, s cosL), and the torque t about the deformed EA, whose
         * unit vector is cphi (-sinL, cosL, 0) + sphi z: a nose-up t is the moment vector
         * -t e_EA, with components t cphi sinL about body x (roll) and t cphi cosL nose up. */
        const double Fz = N * cphi; /* vertical force per length */
        const double tc = t * cphi; /* torque per length, projected on the horizontal */
        o->lift += Fz * le;
        o->M += (Fz * y + tc * m->sinL) * le;
        o->pitch += (tc * m->cosL - Fz * m->s_m[e] * m->sinL) * le;
        if (!tangent)
            continue;
        /* b = d alpha_n / du */
        double b[6];
        const double *dth = m->dth + 6 * e;
        for (int k = 0; k < 6; k++)
            b[k] = dadwp * dwp[k] + dth[k];
        const double dN = qn * cn * cla, dt = qn * cn * cn * cma;
        /* Beam e's dofs are 3 (e - 1) + k (k >= 3 only for the root beam: element_loads),
         * so its 6 x 6 block sits at a fixed row stride in the band: column j of the block
         * is contiguous from the diagonal's address minus j. With the root beam apart, the
         * block's loops have constant bounds and vectorise; every entry receives the same
         * operations, in the same order, as through band() one entry at a time. */
        double u[6];
        for (int i = 0; i < 6; i++)
            u[i] = dN * fq[i] + dt * ft[i];
        if (e > 0)
            tangent_block(s->T, 3 * (e - 1), 0, u, b);
        else
            tangent_block(s->T, -3, 3, u, b);
    }
    if (s->timing) {
        s->tm.section_s += tsec;
        s->tm.assembly_s += now_s() - t0 - tsec;
        s->tm.n_eval++;
    }
}

/* The output gradients dlift/dd, dM/dd (into s->glift, s->gM) at the state of the last
 * load evaluation, from its station arrays. Only the sensitivities need them, i.e. only
 * the converged point's evaluation: apart from eval_loads, they are not formed at the
 * iterates before it (the same expressions as eval_loads' tangent, the same bits). */
static void output_gradients(saw_aero_solver *s)
{
    const saw_aero_model *m = s->m;
    const double qn = s->q_n, le = m->l_e;
    const double dwp[6] = {-1.5 / le, -0.25, 0.0, 1.5 / le, -0.25, 0.0};
    memset(s->glift, 0, (size_t)s->ndof * sizeof(double));
    memset(s->gM, 0, (size_t)s->ndof * sizeof(double));
    for (int e = 0; e < s->n; e++) {
        const double cl = s->cl[e], cm = s->cm[e], cla = s->cla[e], cma = s->cma[e];
        const double wp = s->wp[e], cphi = s->cphi[e], dadwp = s->dadwp[e];
        const double dcphi = -wp * cphi * cphi * cphi;
        const double y = m->y_m[e];
        const double cn = m->c_n[e];
        const double N = qn * cn * cl, t = qn * cn * cn * cm;
        const double dN = qn * cn * cla, dt = qn * cn * cn * cma;
        const int *gd = m->gd + 6 * e;
        for (int j = 0; j < 6; j++) {
            if (gd[j] < 0)
                continue;
            const double bj = dadwp * dwp[j] + m->dth[6 * e + j]; /* d alpha_n / du_j */
            /* d(N cphi)/du_j and d(t cphi)/du_j */
            const double dFz = dN * bj * cphi + N * dcphi * dwp[j];
            const double dtc = dt * bj * cphi + t * dcphi * dwp[j];
            s->glift[gd[j]] += dFz * le;
            s->gM[gd[j]] += (dFz * y + dtc * m->sinL) * le;
        }
    }
}

/* Band LU of s->T in place; returns the sign of det T = prod U_ii * (-1)^(row swaps)
 * (0 if singular). */
static int factor_tangent(saw_aero_solver *s)
{
    double t0 = s->timing ? now_s() : 0.0;
    const int nd = s->ndof;
    int info = saw_band_factor(nd, BAND_KL, BAND_KU, s->T, BAND_LD, s->ipiv);
    int sign = 1;
    if (info != 0) {
        sign = 0;
    } else {
        for (int i = 0; i < nd; i++) {
            if (s->T[band(i, i)] < 0)
                sign = -sign;
            if (s->ipiv[i] != i)
                sign = -sign;
        }
    }
    if (s->timing) {
        s->tm.factor_s += now_s() - t0;
        s->tm.n_factor++;
    }
    return sign;
}

static void lu_solve(saw_aero_solver *s, double *b, int nrhs)
{
    double t0 = s->timing ? now_s() : 0.0;
    saw_band_solve(s->ndof, BAND_KL, BAND_KU, nrhs, s->T, BAND_LD, s->ipiv, b, s->ndof);
    if (s->timing)
        s->tm.factor_s += now_s() - t0;
}

static double norm2(const double *x, int n)
{
    double a = 0.0;
    for (int i = 0; i < n; i++)
        a += x[i] * x[i];
    return sqrt(a);
}

/* R = K d - F; returns |R| / |F| (|R| when F = 0) and in *floor the relative residual
 * that round-off alone leaves: each row of K d sums at most 11 products (the band), so its
 * error is below ~11 eps sum_j |K_ij d_j| (Higham, Accuracy and Stability, eq. 3.5), which
 * for short beams (K ~ EI/l^3) can exceed the tolerance asked for. */
static double residual(saw_aero_solver *s, const double *d, double *floor_rel)
{
    const int nd = s->ndof;
    const double *Kb = s->m->Kband;
    double fl = 0.0;
    for (int i = 0; i < nd; i++) {
#if defined(__SSE2__)
        /* Two interior rows at once: each row's two sums are chains of 11 additions, and
         * a row at a time they did not overlap enough; the lanes hold rows i and i + 1, with
         * each row's terms in the scalar loop's order (the same bits). K(i + 1, j + 1) lies
         * BAND_LD past K(i, j) in band storage. */
        if (i >= BAND_KL && i + 1 + BAND_KU < nd) {
            const __m128d sign = _mm_set1_pd(-0.0);
            const __m128d f = _mm_loadu_pd(s->F + i);
            __m128d r = _mm_xor_pd(f, sign), a = _mm_andnot_pd(sign, f);
            const double *k0 = Kb + band(i, i - BAND_KL);
            const double *dj = d + i - BAND_KL;
            for (int t = 0; t <= BAND_KL + BAND_KU; t++) {
                const double *kt = k0 + t * (BAND_LD - 1);
                const __m128d kd =
                    _mm_mul_pd(_mm_loadh_pd(_mm_load_sd(kt), kt + BAND_LD), _mm_loadu_pd(dj + t));
                r = _mm_add_pd(r, kd);
                a = _mm_add_pd(a, _mm_andnot_pd(sign, kd));
            }
            _mm_storeu_pd(s->R + i, r);
            const double a0 = _mm_cvtsd_f64(a), a1 = _mm_cvtsd_f64(_mm_unpackhi_pd(a, a));
            fl += a0 * a0;
            fl += a1 * a1;
            i++;
            continue;
        }
#endif
        double r = -s->F[i], a = fabs(s->F[i]);
        const int j0 = i - BAND_KL > 0 ? i - BAND_KL : 0,
                  j1 = i + BAND_KU < nd ? i + BAND_KU : nd - 1;
        for (int j = j0; j <= j1; j++) {
            const double kd = Kb[band(i, j)] * d[j];
            r += kd;
            a += fabs(kd);
        }
        s->R[i] = r;
        fl += a * a;
    }
    const double r = norm2(s->R, nd), f = norm2(s->F, nd);
    const double eps_row = 16.0 * 2.220446049250313e-16; /* 11 terms, rounded up */
    *floor_rel = f > 0 ? eps_row * sqrt(fl) / f : 0.0;
    return f > 0 ? r / f : r;
}

static int check_point(const saw_aero_model *m, const saw_aero_point *pt, saw_error *err)
{
    const saw_wing *w = &m->wing;
    if (!pt)
        return saw_error_set(err, SAW_E_INVAL, "aero solve: no point");
    /* name the input a NaN / Inf came in by (docs/reliability.md: refused with its origin) */
    const double in[6] = {pt->tef_deg,   pt->lef_deg, pt->alpha_deg,
                          pt->speed_m_s, pt->p_rad_s, pt->wg_m_s};
    static const char *const in_name[6] = {"tef_deg",   "lef_deg", "alpha_deg",
                                           "speed_m_s", "p_rad_s", "wg_m_s"};
    for (int k = 0; k < 6; k++)
        if (!isfinite(in[k]))
            return saw_error_set(err, SAW_E_DOMAIN, "aero solve: %s = %g: must be finite",
                                 in_name[k], in[k]);
    if (!(pt->speed_m_s > 0))
        return saw_error_set(err, SAW_E_DOMAIN, "aero solve: speed_m_s must be > 0, got %g",
                             pt->speed_m_s);
    if (pt->tef_deg < w->te_min_deg || pt->tef_deg > w->te_max_deg)
        return saw_error_set(err, SAW_E_DOMAIN,
                             "aero solve: tef_deg %g outside the config's [%g, %g]", pt->tef_deg,
                             w->te_min_deg, w->te_max_deg);
    if (pt->lef_deg < w->le_min_deg || pt->lef_deg > w->le_max_deg)
        return saw_error_set(err, SAW_E_DOMAIN,
                             "aero solve: lef_deg %g outside the config's [%g, %g]", pt->lef_deg,
                             w->le_min_deg, w->le_max_deg);
    if (fabs(pt->alpha_deg) > 45.0)
        return saw_error_set(err, SAW_E_DOMAIN, "aero solve: |alpha_deg| must be <= 45, got %g",
                             pt->alpha_deg);
    return SAW_OK;
}

/* Attach the geometry of each station for this point. */
static int bind_sections(saw_aero_solver *s, const saw_aero_point *pt, saw_error *err)
{
    s->lru.clock++;
    for (int e = 0; e < s->n; e++) {
        double te, le;
        station_key(s->m, e, pt->tef_deg, pt->lef_deg, &te, &le);
        if (e > 0) {
            double te0, le0;
            station_key(s->m, e - 1, pt->tef_deg, pt->lef_deg, &te0, &le0);
            if (te0 == te && le0 == le) {
                s->sec[e] = s->sec[e - 1];
                continue;
            }
        }
        int rc = saw_aero_lru_get(&s->lru, &s->m->sections, te, le, &s->sec[e], err);
        if (rc != SAW_OK)
            return rc;
    }
    return SAW_OK;
}

/* ---------------------------------------------------------------- the lattice coupling */

/* alpha_i = Dm G + c0 at each station, G = x[nd..]. */
static void set_induced(saw_aero_solver *s, const double *G)
{
    const int ng = s->m->ng;
    const double *Dm = s->vw.Dm;
    for (int e = 0; e < ng; e++)
        s->ai[e] = s->vw.c0[e];
    for (int f = 0; f < ng; f++) {
        const double g = G[f];
        const double *col = Dm + (size_t)f * ng;
        for (int e = 0; e < ng; e++)
            s->ai[e] += col[e] * g;
    }
}

/* R_G = G - h cl; returns |R_G| / |h cl| (|R_G| when the loads vanish). */
static double residual_G(saw_aero_solver *s, const double *G)
{
    const saw_aero_model *m = s->m;
    double r = 0.0, f = 0.0;
    for (int e = 0; e < m->ng; e++) {
        const double hc = m->h[e] * s->cl[e];
        s->vw.RG[e] = G[e] - hc;
        r += s->vw.RG[e] * s->vw.RG[e];
        f += hc * hc;
    }
    return f > 0 ? sqrt(r / f) : sqrt(r);
}

/* b = d alpha_n / du over beam e's local dofs (eval_loads' kinematics). */
static void alpha_n_gradient(const saw_aero_solver *s, int e, double b[6])
{
    const double le = s->m->l_e;
    const double dwp[6] = {-1.5 / le, -0.25, 0.0, 1.5 / le, -0.25, 0.0};
    for (int k = 0; k < 6; k++)
        b[k] = s->dadwp[e] * dwp[k] + s->m->dth[6 * e + k];
}

/* Factor the coupled tangent: the band A (already in s->T) by LU, X = A^-1 B with
 * B[:, f] = sum_e (dN_e fq_e + dt_e ft_e) (cphi_e / cos L) Dm[e][f] (d R_d / d G), and the
 * Schur complement S = E - C X, E = I + diag(h cla cphi / cos L) Dm, C[e] = -h cla b_e.
 * Returns the sign of det T = det A det S (0: singular). */
static int coupled_factor(saw_aero_solver *s)
{
    const saw_aero_model *m = s->m;
    const int nd = s->ndof, ng = m->ng;
    vlm_work *w = &s->vw;
    int sign = factor_tangent(s);
    if (sign == 0)
        return 0;
    double t0 = s->timing ? now_s() : 0.0;
    const int np = m->lat.np;
    memset(w->X, 0, (size_t)nd * (size_t)np * sizeof(double));
    for (int e = 0; e < ng; e++) {
        const double cn = m->c_n[e], qn = s->q_n, scale = s->cphi[e] / m->cosL;
        const double dN = qn * cn * s->cla[e] * scale, dt = qn * cn * cn * s->cma[e] * scale;
        const double *fq = m->fq + 6 * e, *ft = m->ft + 6 * e;
        const int *gd = m->gd + 6 * e;
        for (int k = 0; k < 6; k++) {
            if (gd[k] < 0)
                continue;
            const double pk = dN * fq[k] + dt * ft[k];
            double *row = w->X + (size_t)gd[k] * np;
            const double *drow = w->DmT + (size_t)e * np;
            for (int f = 0; f < np; f++)
                row[f] += pk * drow[f];
        }
    }
    saw_aero_vlm_band_solve_rows(nd, BAND_KL, BAND_KU, np, s->T, BAND_LD, s->ipiv, w->X);
    for (int e = 0; e < ng; e++) {
        const double hc = m->h[e] * s->cla[e];
        double b[6];
        alpha_n_gradient(s, e, b);
        const int *gd = m->gd + 6 * e;
        const double ed = hc * s->cphi[e] / m->cosL;
        for (int f = 0; f < ng; f++)
            w->S[e + (size_t)f * ng] = (e == f ? 1.0 : 0.0) + ed * w->Dm[e + (size_t)f * ng];
        for (int k = 0; k < 6; k++) {
            if (gd[k] < 0)
                continue;
            const double hb = hc * b[k];
            const double *row = w->X + (size_t)gd[k] * np;
            for (int f = 0; f < ng; f++)
                w->S[e + (size_t)f * ng] += hb * row[f];
        }
    }
    sign *= saw_aero_vlm_lu(ng, w->S, w->piv);
    if (s->timing)
        s->tm.factor_s += now_s() - t0;
    return sign;
}

/* Solve T [dd; dG] = [rd; rg] for nrhs columns in place (rd: nd x nrhs, rg: ng x nrhs),
 * with coupled_factor's factors: y = A^-1 rd, dG = S^-1 (rg - C y), dd = y - X dG. */
static void coupled_solve(saw_aero_solver *s, double *rd, double *rg, int nrhs)
{
    const saw_aero_model *m = s->m;
    const int nd = s->ndof, ng = m->ng;
    const vlm_work *w = &s->vw;
    double t0 = s->timing ? now_s() : 0.0;
    saw_band_solve(nd, BAND_KL, BAND_KU, nrhs, s->T, BAND_LD, s->ipiv, rd, nd);
    for (int r = 0; r < nrhs; r++) {
        const double *y = rd + (size_t)r * nd;
        double *g = rg + (size_t)r * ng;
        for (int e = 0; e < ng; e++) {
            double b[6];
            alpha_n_gradient(s, e, b);
            const int *gd = m->gd + 6 * e;
            double cy = 0.0;
            for (int k = 0; k < 6; k++)
                if (gd[k] >= 0)
                    cy += b[k] * y[gd[k]];
            g[e] += m->h[e] * s->cla[e] * cy; /* rg - C y, C = -h cla b */
        }
    }
    saw_aero_vlm_lu_solve(ng, w->S, w->piv, rg, nrhs);
    for (int r = 0; r < nrhs; r++) {
        double *y = rd + (size_t)r * nd;
        const double *g = rg + (size_t)r * ng;
        for (int i = 0; i < nd; i++) {
            const double *row = w->X + (size_t)i * m->lat.np;
            double a = 0.0;
            for (int f = 0; f < ng; f++)
                a += row[f] * g[f];
            y[i] -= a;
        }
    }
    if (s->timing)
        s->tm.factor_s += now_s() - t0;
}

/* d lift / d G and d M / d G at the last evaluation: through alpha_n, d alpha_n,e / d G_f =
 * -(cphi_e / cos L) Dm[e][f]. */
static void output_gradient_G(saw_aero_solver *s)
{
    const saw_aero_model *m = s->m;
    const int ng = m->ng;
    vlm_work *w = &s->vw;
    for (int f = 0; f < ng; f++)
        w->gGl[f] = w->gGM[f] = 0.0;
    for (int e = 0; e < ng; e++) {
        const double cn = m->c_n[e], qn = s->q_n, cphi = s->cphi[e], le = m->l_e;
        const double dN = qn * cn * s->cla[e], dt = qn * cn * cn * s->cma[e];
        const double dl = dN * cphi * le, dM = (dN * m->y_m[e] + dt * m->sinL) * cphi * le;
        const double da = -cphi / m->cosL;
        for (int f = 0; f < ng; f++) {
            const double dmf = w->Dm[e + (size_t)f * ng] * da;
            w->gGl[f] += dl * dmf;
            w->gGM[f] += dM * dmf;
        }
    }
}

static void set_nan(saw_aero_result *r)
{
    r->lift_N = r->M_Nm = r->pitch_Nm = r->tip_w_m = r->tip_twist_deg = NAN;
    r->dlift_dtef = r->dM_dtef = r->dlift_dlef = r->dM_dlef = NAN;
    r->dlift_dp = r->dM_dp = r->dlift_dalpha = r->dM_dalpha = NAN;
}

/* Sensitivities from the factored converged tangent (s->T holds its LU). */
static void sensitivities(saw_aero_solver *s, const saw_aero_point *pt, saw_aero_result *res)
{
    const saw_aero_model *m = s->m;
    const int nd = s->ndof;
    const double qn = s->q_n, V = pt->speed_m_s, le = m->l_e, xref = m->wing.ea_xc;
    const double h = 2.0 * FLAP_H_DEG * DEG;
    double direct_lift[4] = {0}, direct_M[4] = {0};
    output_gradients(s);
    double *B = s->rhs; /* columns: tef, lef, p, alpha and (strip theory) V */
    memset(B, 0, 5 * (size_t)nd * sizeof(double));
    const int ng = m->ng;
    double *BG = s->vw.BG; /* the circulations' columns (vlm): h dcl */
    for (int e = 0; e < s->n; e++) {
        const double cn = m->c_n[e], y = m->y_m[e], cphi = s->cphi[e];
        double dcl[4], dcm[4];
        for (int x = 0; x < 2; x++) {
            const int on = x == 0 ? m->in_te[e] : m->in_le[e];
            if (!on) {
                dcl[x] = dcm[x] = 0.0;
                continue;
            }
            /* the same angle as the geometry's own section: its cosine and sine */
            saw_section_coef cp, cm;
            saw_section_eval_cs(s->sec[e]->sec[x == 0 ? 1 : 3], s->ca[e], s->sa[e], xref, &cp);
            saw_section_eval_cs(s->sec[e]->sec[x == 0 ? 2 : 4], s->ca[e], s->sa[e], xref, &cm);
            dcl[x] = (cp.cl - cm.cl) / h;
            dcm[x] = (cp.cm_ref - cm.cm_ref) / h;
        }
        const double da_dp = cphi * y / (V * m->cosL);
        /* with the lattice the base state's induction c0 moves with alpha too */
        const double da_dalpha = ng ? cphi / m->cosL * (1.0 - s->vw.dc0[e]) : cphi / m->cosL;
        dcl[2] = s->cla[e] * da_dp;
        dcm[2] = s->cma[e] * da_dp;
        dcl[3] = s->cla[e] * da_dalpha;
        dcm[3] = s->cma[e] * da_dalpha;
        const double *fq = m->fq + 6 * e, *ft = m->ft + 6 * e;
        const int *gd = m->gd + 6 * e;
        {
            /* dF/dV at fixed d (and G), the predictor's right-hand side: q_n ~ V^2, the roll
             * rate's and the gust's angles ~ 1/V and, with the lattice, the base state's
             * induction c0, which moves with the speed */
            const double da_dV =
                ng ? -cphi * ((pt->p_rad_s * y + pt->wg_m_s) / (V * V) + s->vw.dc0V[e]) / m->cosL
                   : -cphi * (pt->p_rad_s * y + pt->wg_m_s) / (V * V * m->cosL);
            if (ng)
                BG[4 * (size_t)ng + e] = m->h[e] * s->cla[e] * da_dV;
            const double N = qn * cn * s->cl[e], t = qn * cn * cn * s->cm[e];
            const double dNV = 2.0 * N / V + qn * cn * s->cla[e] * da_dV;
            const double dtV = 2.0 * t / V + qn * cn * cn * s->cma[e] * da_dV;
            double *BV = B + 4 * (size_t)nd;
            if (e > 0)
                add_loads(BV + 3 * (e - 1), dNV, fq, dtV, ft);
            else
                for (int k = 0; k < 6; k++)
                    if (gd[k] >= 0)
                        BV[gd[k]] += dNV * fq[k] + dtV * ft[k];
        }
        for (int x = 0; x < 4 && ng; x++)
            BG[(size_t)x * ng + e] = m->h[e] * dcl[x];
        for (int x = 0; x < 4; x++) {
            const double dN = qn * cn * dcl[x], dt = qn * cn * cn * dcm[x];
            double *Bx = B + (size_t)x * nd;
            if (e > 0) /* contiguous dofs, as in eval_loads */
                add_loads(Bx + 3 * (e - 1), dN, fq, dt, ft);
            else
                for (int k = 0; k < 6; k++)
                    if (gd[k] >= 0)
                        Bx[gd[k]] += dN * fq[k] + dt * ft[k];
            direct_lift[x] += dN * cphi * le;
            direct_M[x] += (dN * y + dt * m->sinL) * cphi * le; /* as eval_loads' M */
        }
    }
    if (ng) {
        coupled_solve(s, B, BG, 5);
        output_gradient_G(s);
        memcpy(s->vw.dG_alpha, BG + 3 * (size_t)ng, (size_t)ng * sizeof(double));
        memcpy(s->vw.dG_V, BG + 4 * (size_t)ng, (size_t)ng * sizeof(double));
    } else {
        lu_solve(s, B, 5);
    }
    if (s->keep_pred) {
        /* the solution and its tangent along speed, for a warm start from it */
        struct pred_slot *ps = &s->pred[s->pred_next];
        const struct pred_slot *from = s->from;
        const int nx = nd + ng;
        double *dv = ps->ddV; /* (dd/dV, dG/dV); from may be ps, whose ddV is not read */
        memcpy(dv, B + 4 * (size_t)nd, (size_t)nd * sizeof(double));
        if (ng)
            memcpy(dv + nd, BG + 4 * (size_t)ng, (size_t)ng * sizeof(double));
        s->pred_next = (s->pred_next + 1) % PRED_SLOTS;
        /* Started from an earlier solution d1 at V1 of the same line: the quadratic through
         * it that has this solution's value and slope, d + dv h + c h^2 with
         * c = (d1 - d + dv h1) / h1^2, h1 = V - V1 (element by element: from may be ps) */
        ps->curved = from != NULL;
        if (from) {
            const double h1 = pt->speed_m_s - from->pt.speed_m_s, r = 1.0 / (h1 * h1);
            for (int i = 0; i < nx; i++)
                ps->c[i] = (from->d[i] - s->d[i] + dv[i] * h1) * r;
        }
        ps->used = 1;
        ps->pt = *pt;
        memcpy(ps->d, s->d, (size_t)nx * sizeof(double));
    }
    double dl[4], dM[4];
    for (int x = 0; x < 4; x++) {
        double a = direct_lift[x], b = direct_M[x];
        for (int i = 0; i < nd; i++) {
            a += s->glift[i] * B[(size_t)x * nd + i];
            b += s->gM[i] * B[(size_t)x * nd + i];
        }
        for (int f = 0; f < ng; f++) {
            a += s->vw.gGl[f] * BG[(size_t)x * ng + f];
            b += s->vw.gGM[f] * BG[(size_t)x * ng + f];
        }
        dl[x] = a;
        dM[x] = b;
    }
    res->dlift_dtef = dl[0], res->dM_dtef = dM[0];
    res->dlift_dlef = dl[1], res->dM_dlef = dM[1];
    res->dlift_dp = dl[2], res->dM_dp = dM[2];
    res->dlift_dalpha = dl[3], res->dM_dalpha = dM[3];
}

/* Newton (or the fixed point) from d0 for a checked point; with the lattice the unknowns
 * are x = (d, G) and the induction s->vw.Dm, c0 in use. */
static int solve_core(saw_aero_solver *s, const saw_aero_point *pt, const double *d0,
                      saw_aero_result *res, saw_error *err)
{
    const saw_aero_model *m = s->m;
    const saw_wing *w = &m->wing;
    int rc = bind_sections(s, pt, err);
    if (rc != SAW_OK)
        return rc;
    const int nd = s->ndof, ng = m->ng, nx = nd + ng;
    double *G = s->d + nd;
    memset(res, 0, sizeof *res);
    s->pt = *pt;
    s->have_state = 1;
    const double V = pt->speed_m_s;
    s->q_n = 0.5 * w->rho_kg_m3 * V * V * m->cosL * m->cosL;
    const struct pred_slot *ps = NULL;
    s->from = NULL;
    if (d0 && s->try_pred && w->method != SAW_METHOD_FIXED_POINT)
        for (int k = 0; k < PRED_SLOTS && !ps; k++) {
            const struct pred_slot *q = &s->pred[k];
            if (q->used && q->pt.tef_deg == pt->tef_deg && q->pt.lef_deg == pt->lef_deg &&
                q->pt.alpha_deg == pt->alpha_deg && q->pt.p_rad_s == pt->p_rad_s &&
                q->pt.wg_m_s == pt->wg_m_s && memcmp(q->d, d0, (size_t)nx * sizeof(double)) == 0)
                ps = q;
        }
    if (ps) {
        /* d0 is a solution of this solver at another speed on the same line: start from
         * its extrapolation d0 + (V - V0) dd/dV (+ c (V - V0)^2), which the first Newton
         * step would otherwise have to make, at the cost of a factorisation. It is trusted
         * only as a small correction, where the solution moves by at most half its size:
         * over longer steps, and near static divergence where dd/dV grows without bound, it
         * could carry Newton to another branch of solutions than the one d0 leads to. */
        const double dV = V - ps->pt.speed_m_s, c = ps->curved ? dV : 0.0;
        double dmax = 0.0, smax = 0.0;
        for (int i = 0; i < nd; i++) {
            /* fmax's choice (a NaN element is passed over), without its library call */
            const double ad = fabs(d0[i]), as = fabs((ps->ddV[i] + ps->c[i] * c) * dV);
            dmax = ad > dmax ? ad : dmax;
            smax = as > smax ? as : smax;
        }
        if (!(smax <= 0.5 * dmax))
            ps = NULL;
        /* the circulations (vlm) under the same limit, on their own scale */
        if (ps && ng) {
            dmax = smax = 0.0;
            for (int i = nd; i < nx; i++) {
                const double ad = fabs(d0[i]), as = fabs((ps->ddV[i] + ps->c[i] * c) * dV);
                dmax = ad > dmax ? ad : dmax;
                smax = as > smax ? as : smax;
            }
            if (!(smax <= 0.5 * dmax))
                ps = NULL;
        }
    }
    if (ps) {
        const double dV = V - ps->pt.speed_m_s;
        if (ps->curved)
            for (int i = 0; i < nx; i++)
                s->d[i] = d0[i] + (ps->ddV[i] + ps->c[i] * dV) * dV;
        else
            for (int i = 0; i < nx; i++)
                s->d[i] = d0[i] + dV * ps->ddV[i];
        s->from = ps;
    } else if (d0)
        memcpy(s->d, d0, (size_t)nx * sizeof(double));
    else
        memset(s->d, 0, (size_t)nx * sizeof(double));
    const int newton = w->method != SAW_METHOD_FIXED_POINT;
    const int max_iter = w->max_iter > 0 ? w->max_iter : 50;
    const double tol = w->tol > 0 ? w->tol : 1e-10;
    loads_out o;
    int status = SAW_AERO_NOT_CONVERGED, it = 0, det_sign = 1;
    double rel = INFINITY, rel_prev = INFINITY, lambda = 1.0;
    int backtracks = 0;
    s->nhist = 0;
    for (;;) {
        if (ng)
            set_induced(s, G);
        eval_loads(s, pt, s->d, newton, &o);
        double floor_rel;
        rel = residual(s, s->d, &floor_rel);
        /* the circulation rows hold a handful of terms: their floor is a few eps */
        const double rel_g = ng ? residual_G(s, G) : 0.0;
        const int ok_d = rel <= tol || rel <= floor_rel, ok_g = rel_g <= tol || rel_g <= 1e-14;
        rel = rel > rel_g ? rel : rel_g;
        s->hist[s->nhist++] = rel;
        if (ng && newton && it > 0 && !(rel < rel_prev) && backtracks < MAX_BACKTRACKS) {
            /* Far from the solution a full step can throw a section's angle into another
             * branch of the periodic panel-method Cl (alpha + 2 pi k): halve it and
             * re-evaluate. Near the solution the full step always decreases the residual,
             * so Newton's quadratic rate is untouched. */
            lambda *= 0.5;
            backtracks++;
            for (int i = 0; i < nd; i++)
                s->d[i] += lambda * s->dsave[i];
            for (int e = 0; e < ng; e++)
                G[e] += lambda * s->vw.BG[e];
            s->nhist--; /* the history holds the accepted iterates */
            continue;
        }
        if (!isfinite(rel))
            break;
        /* converged at the tolerance, or at the round-off floor when that lies above it */
        if (ok_d && ok_g) {
            status = SAW_AERO_CONVERGED;
            break;
        }
        if (it >= max_iter)
            break;
        if (newton && ng) {
            det_sign = coupled_factor(s);
            if (det_sign == 0)
                break;
            coupled_solve(s, s->R, s->vw.RG, 1);
            rel_prev = rel;
            lambda = 1.0;
            backtracks = 0;
            /* the step, kept for halving (dsave and BG are free during the iteration) */
            memcpy(s->dsave, s->R, (size_t)nd * sizeof(double));
            memcpy(s->vw.BG, s->vw.RG, (size_t)ng * sizeof(double));
            for (int i = 0; i < nd; i++)
                s->d[i] -= s->R[i];
            for (int e = 0; e < ng; e++)
                G[e] -= s->vw.RG[e];
        } else if (newton) {
            det_sign = factor_tangent(s);
            if (det_sign == 0)
                break;
            lu_solve(s, s->R, 1);
            for (int i = 0; i < nd; i++)
                s->d[i] -= s->R[i];
        } else {
            /* eq. (3): K d_{j+1} = F(d_j) with the beam's Cholesky factor */
            memcpy(s->dsave, s->F, (size_t)nd * sizeof(double));
            double t0 = s->timing ? now_s() : 0.0;
            rc = saw_beam_solve(m->beam, s->dsave, 1, err);
            if (s->timing)
                s->tm.factor_s += now_s() - t0;
            if (rc != SAW_OK)
                return rc;
            memcpy(s->d, s->dsave, (size_t)nd * sizeof(double));
        }
        it++;
    }
    res->iterations = it;
    res->residual = rel;
    if (status != SAW_AERO_CONVERGED) {
        /* Past divergence Newton can still wander; judge by the tangent where it stopped. */
        if (isfinite(rel)) {
            if (ng)
                set_induced(s, G);
            eval_loads(s, pt, s->d, 1, &o);
            det_sign = ng ? coupled_factor(s) : factor_tangent(s);
        } else {
            det_sign = 0;
        }
        res->status = det_sign > 0 ? SAW_AERO_NOT_CONVERGED : SAW_AERO_DIVERGED;
        set_nan(res);
        return SAW_OK;
    }
    if (!newton)
        eval_loads(s, pt, s->d, 1, &o);
    det_sign = ng ? coupled_factor(s) : factor_tangent(s);
    if (det_sign <= 0) {
        res->status = SAW_AERO_DIVERGED;
        set_nan(res);
        return SAW_OK;
    }
    res->status = SAW_AERO_CONVERGED;
    for (int e = 0; e < s->n; e++)
        if (fabs(s->cl[e]) > w->cl_max)
            res->status = SAW_AERO_STALLED;
    res->lift_N = o.lift;
    res->M_Nm = o.M;
    res->pitch_Nm = o.pitch;
    const double *tip = s->d + nd - 3;
    res->tip_w_m = tip[0];
    res->tip_twist_deg = (tip[2] * m->cosL - tip[1] * m->sinL) / DEG;
    sensitivities(s, pt, res);
    return SAW_OK;
}

/* The slot of a base state (alpha, V, wg) in the workspace's cache: its own (*hit = 1) or
 * the one to overwrite, an empty or the least recently used of its set. */
static double *base_slot(saw_aero_solver *s, const double key[3], int *hit)
{
    /* the keys' low mantissa bits are mostly zero (grid values like 20.0, 22.0): mix every
     * bit into the set index (splitmix64's finaliser, Steele et al., OOPSLA 2014) */
    unsigned long long hsh = 0;
    for (int k = 0; k < 3; k++) {
        unsigned long long b;
        memcpy(&b, &key[k], sizeof b);
        hsh ^= b + 0x9e3779b97f4a7c15ull + (hsh << 6) + (hsh >> 2);
        hsh = (hsh ^ (hsh >> 30)) * 0xbf58476d1ce4e5b9ull;
        hsh = (hsh ^ (hsh >> 27)) * 0x94d049bb133111ebull;
        hsh ^= hsh >> 31;
    }
    vlm_work *w = &s->vw;
    const size_t stride = 4 + (size_t)s->ndof + 3 * (size_t)s->m->ng;
    const size_t set = (size_t)(hsh % BASE_SETS) * BASE_WAYS;
    size_t victim = set;
    w->clock++;
    for (size_t i = set; i < set + BASE_WAYS; i++) {
        double *sl = w->cache + i * stride;
        if (memcmp(sl, key, 3 * sizeof(double)) == 0) {
            w->stamp[i] = w->clock;
            *hit = 1;
            return sl;
        }
        if (w->stamp[i] < w->stamp[victim])
            victim = i;
    }
    w->stamp[victim] = w->clock;
    *hit = 0;
    return w->cache + victim * stride;
}

/* The symmetric base state of a point: the clean wing (no surface deflection, no roll
 * rate) at its alpha, V and gust under the symmetric image, solved from rest so that it
 * depends on the point alone (docs/theory.md §3.1, "Images"). The slot returned in *slot
 * holds the key, the status, the state (d, G0) and d G0 / d alpha. */
static int base_state(saw_aero_solver *s, const saw_aero_point *pt, const double **slot,
                      saw_error *err)
{
    const int nd = s->ndof, ng = s->m->ng;
    const double key[3] = {pt->alpha_deg, pt->speed_m_s, pt->wg_m_s};
    int hit;
    double *sl = base_slot(s, key, &hit);
    *slot = sl;
    if (hit)
        return SAW_OK;
    sl[0] = NAN; /* until it is filled */
    saw_aero_point p0 = *pt;
    p0.tef_deg = p0.lef_deg = p0.p_rad_s = 0.0;
    s->vw.Dm = s->m->lat.Ds;
    s->vw.DmT = s->m->lat.DsT;
    memset(s->vw.c0, 0, (size_t)ng * sizeof(double));
    memset(s->vw.dc0, 0, (size_t)ng * sizeof(double));
    memset(s->vw.dc0V, 0, (size_t)ng * sizeof(double));
    saw_aero_result r0;
    s->keep_pred = s->try_pred = 0;
    int rc = solve_core(s, &p0, NULL, &r0, err);
    if (rc != SAW_OK)
        return rc;
    memcpy(sl, key, sizeof key);
    sl[3] = r0.status;
    memcpy(sl + 4, s->d, (size_t)(nd + ng) * sizeof(double));
    memcpy(sl + 4 + nd + ng, s->vw.dG_alpha, (size_t)ng * sizeof(double));
    memcpy(sl + 4 + nd + 2 * ng, s->vw.dG_V, (size_t)ng * sizeof(double));
    return SAW_OK;
}

/* Induction about the base state: alpha_i = Ds G0 + Da (G - G0) = Da G + (Ds - Da) G0;
 * with its derivatives along alpha (dG0) and speed (dG0V). */
static void set_increment_induction(saw_aero_solver *s, const double *G0, const double *dG0,
                                    const double *dG0V)
{
    const saw_aero_model *m = s->m;
    const int ng = m->ng;
    vlm_work *w = &s->vw;
    w->Dm = m->lat.Da;
    w->DmT = m->lat.DaT;
    for (int e = 0; e < ng; e++) {
        double c = 0.0, dc = 0.0, dcV = 0.0;
        for (int f = 0; f < ng; f++) {
            const double dd = m->lat.Ds[e + (size_t)f * ng] - m->lat.Da[e + (size_t)f * ng];
            c += dd * G0[f];
            dc += dd * dG0[f];
            dcV += dd * dG0V[f];
        }
        w->c0[e] = c;
        w->dc0[e] = dc;
        w->dc0V[e] = dcV;
    }
}

int saw_aero_solve(saw_aero_solver *s, const saw_aero_point *pt, const double *d0,
                   saw_aero_result *res, saw_error *err)
{
    if (!s || !res)
        return saw_error_set(err, SAW_E_INVAL, "aero solve: needs a solver and a result");
    int rc = check_point(s->m, pt, err);
    if (rc != SAW_OK)
        return rc;
    s->keep_pred = s->try_pred = 1;
    if (!s->m->ng)
        return solve_core(s, pt, d0, res, err);
    const double *slot;
    rc = base_state(s, pt, &slot, err);
    if (rc != SAW_OK)
        return rc;
    if (slot[3] == SAW_AERO_NOT_CONVERGED || slot[3] == SAW_AERO_DIVERGED) {
        /* the symmetric wing itself has no solution here */
        memset(res, 0, sizeof *res);
        res->status = (int)slot[3];
        set_nan(res);
        return SAW_OK;
    }
    const double *x0 = slot + 4; /* the base state: the start when no warm start is given */
    const int ng = s->m->ng;
    set_increment_induction(s, x0 + s->ndof, x0 + s->ndof + ng, x0 + s->ndof + 2 * ng);
    /* the predictor reads only a start the caller gave (x0 is no slot's solution) */
    s->keep_pred = 1;
    s->try_pred = d0 != NULL;
    return solve_core(s, pt, d0 ? d0 : x0, res, err);
}

const double *saw_aero_solver_state(const saw_aero_solver *s)
{
    return s->d;
}

int saw_aero_solver_stations(const saw_aero_solver *s, saw_aero_station *st)
{
    if (!s || !st || !s->have_state)
        return SAW_E_INVAL;
    const saw_aero_model *m = s->m;
    for (int e = 0; e < s->n; e++) {
        double u[6];
        local_dofs(m, e, s->d, u);
        const double le = m->l_e;
        st[e].s_m = m->s_m[e];
        st[e].y_m = m->y_m[e];
        /* Exact mid-point values of the element under its uniform loads N and t (P. Tong,
         * AIAA J. 7(1), 1969: nodal values exact; the interior adds the clamped-clamped
         * particular solution, which for the coupled element is t l^2/(8 GJ) in twist and
         * N l^4/(384 EIb) in deflection, EIb = EI - K^2/GJ, whatever K): the nodal
         * interpolants (Hermite w, the twist with its bubble) plus those two terms. */
        const saw_wing *w = &m->wing;
        const double cn = m->c_n[e], t = s->q_n * cn * cn * s->cm[e];
        const double EIb = w->EI[e] - w->K[e] * w->K[e] / w->GJ[e];
        st[e].w_m = 0.5 * (u[0] + u[3]) + le * (u[1] - u[4]) / 8.0 +
                    s->Nn[e] * le * le * le * le / (384.0 * EIb);
        st[e].theta_deg = (s->th[e] + t * le * le / (8.0 * w->GJ[e])) / DEG;
        st[e].alpha_n_deg = s->alpha_n[e] / DEG;
        st[e].cl = s->cl[e];
        st[e].lift_N_m = s->Nn[e];
        st[e].torque_Nm_m = t;
        st[e].alpha_i_deg = s->ai[e] / DEG;
    }
    return SAW_OK;
}

int saw_aero_solver_history(const saw_aero_solver *s, const double **rel)
{
    *rel = s->hist;
    return s->nhist;
}

void saw_aero_solver_set_timing(saw_aero_solver *s, int on)
{
    s->timing = on;
    memset(&s->tm, 0, sizeof s->tm);
}

void saw_aero_solver_get_timing(const saw_aero_solver *s, saw_aero_timing *t)
{
    *t = s->tm;
}

/* ---------------------------------------------------------------- linearized tangent */

/* The rigid wing's circulations at d = 0 under the symmetric image: Newton on G alone,
 * E dG = R_G with E = I + diag(h cla cphi / cos L) Ds (vlm only). */
static void rigid_circulation(saw_aero_solver *s, const saw_aero_point *pt)
{
    const saw_aero_model *m = s->m;
    const int ng = m->ng;
    vlm_work *w = &s->vw;
    double *G = s->d + s->ndof;
    w->Dm = m->lat.Ds;
    w->DmT = m->lat.DsT;
    memset(w->c0, 0, (size_t)ng * sizeof(double));
    memset(w->dc0, 0, (size_t)ng * sizeof(double));
    loads_out o;
    for (int it = 0; it < 30; it++) {
        set_induced(s, G);
        eval_loads(s, pt, s->d, 0, &o);
        if (!(residual_G(s, G) > 1e-14))
            break;
        for (int f = 0; f < ng; f++)
            for (int e = 0; e < ng; e++)
                w->S[e + (size_t)f * ng] = (e == f ? 1.0 : 0.0) + m->h[e] * s->cla[e] * s->cphi[e] /
                                                                      m->cosL *
                                                                      w->Dm[e + (size_t)f * ng];
        if (saw_aero_vlm_lu(ng, w->S, w->piv) == 0)
            break;
        saw_aero_vlm_lu_solve(ng, w->S, w->piv, w->RG, 1);
        for (int e = 0; e < ng; e++)
            G[e] -= w->RG[e];
    }
}

/* Sign of det of the tangent of the linearized problem at d = 0 and speed V (with the
 * lattice: at the rigid wing's circulations, symmetric image). */
static int lin_det_sign(saw_aero_solver *s, double alpha_deg, double V)
{
    saw_aero_point pt = {0};
    pt.alpha_deg = alpha_deg;
    pt.speed_m_s = V;
    s->q_n = 0.5 * s->m->wing.rho_kg_m3 * V * V * s->m->cosL * s->m->cosL;
    memset(s->d, 0, (size_t)(s->ndof + s->m->ng) * sizeof(double));
    loads_out o;
    if (s->m->ng) {
        rigid_circulation(s, &pt);
        set_induced(s, s->d + s->ndof);
        eval_loads(s, &pt, s->d, 1, &o);
        return coupled_factor(s);
    }
    eval_loads(s, &pt, s->d, 1, &o);
    return factor_tangent(s);
}

const saw_wing *saw_aero_solver_wing(const saw_aero_solver *s)
{
    return &s->m->wing;
}

int saw_aero_solver_linear_det_sign(saw_aero_solver *s, double alpha_deg, double V, int *sign,
                                    saw_error *err)
{
    saw_aero_point p0 = {0};
    p0.alpha_deg = alpha_deg;
    p0.speed_m_s = V;
    int rc = bind_sections(s, &p0, err);
    if (rc != SAW_OK)
        return rc;
    *sign = lin_det_sign(s, alpha_deg, V);
    return SAW_OK;
}
