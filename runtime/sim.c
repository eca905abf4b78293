/*
 * sim.c -- closed-loop roll simulation (see saw/sim.h for the physics and conventions).
 *
 * State vector of the RK4 integration (x[], index formula fixed by the X_* enum):
 *   p [rad/s], phi [rad], I [rad/s^2] (PID integral, in output units), xf (derivative
 *   filter state, [rad/s]), the four surface deflections [rad] (left/right TE, LE),
 *   beta [rad], r [rad/s] (eq. (6) option).
 * The PID is a continuous-time law integrated with the plant, so with ideal actuators and
 * linear aerodynamics the closed loop is a linear ODE and RK4 is 4th-order accurate (the
 * analytic test of eq. (8)-(9) relies on it). What changes only once per step, at the
 * step's start t_n: the gust sample (saw_turb_step, zero-order hold), and the strategies'
 * control effectiveness from the tables (taken from the previous step's first stage,
 * so no algebraic loop with ideal actuators).
 *
 * PID output v is a commanded roll acceleration [rad/s^2]; a strategy turns it into the
 * antisymmetric TE and LE deflections using an effectiveness model B [1/s^2 per rad]:
 *   te          B = B_te(V_ref) (q/q_ref)^k                 (conventional, q-scheduled)
 *   le          B = B_le(V_ref) (q/q_ref)^k
 *   te-reversal B = sign(B_te(V)) max(|B_te(V)|, floor |B_te(V_ref)|), B_te(V) along the
 *               trim curve of the tables: past the TE reversal speed the TE deflects the
 *               other way (the paper's strategy)
 *   allocate    v split over (TE, LE) minimizing w_te d_te^2 + w_le d_le^2 subject to
 *               B_te d_te + B_le d_le = v with the tables' current derivatives, saturated
 *               surfaces fixed at their limit and the rest redistributed to the other.
 * The achieved v (after position limits) feeds the anti-windup.
 */
#include "saw/sim.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "saw/turb.h"

#include "saw/units.h" /* DEG */

enum { X_P = 0, X_PHI, X_I, X_F, X_TEL, X_TER, X_LEL, X_LER, X_BETA, X_R, NX };

const char *const saw_sim_column_names[SAW_SIM_NCOL] = {
    "t_s",       "V_m_s",         "q_Pa",        "alpha_deg",     "p_ref_deg_s", "p_deg_s",
    "phi_deg",   "cmd_tef_L_deg", "tef_L_deg",   "cmd_tef_R_deg", "tef_R_deg",   "cmd_lef_L_deg",
    "lef_L_deg", "cmd_lef_R_deg", "lef_R_deg",   "L_Nm",          "u_g_m_s",     "w_g_m_s",
    "p_g_deg_s", "te_reversed",   "B_te_per_s2", "B_le_per_s2"};

struct saw_sim {
    const saw_scenario *sc;
    volatile sig_atomic_t *stop; /* caller's stop flag or NULL */
    int strategy, mode, per_step;
    saw_sim_aero aero;
    saw_sim_table_aero tab;
    saw_sim_linear_aero lin;
    double mass_kg, Ixx_kgm2, rho_kg_m3, span_m, g_m_s2;
    double v_ref_m_s, q_ref_Pa;
    double A_te, A_le; /* [rad] antisymmetric deflection limits */
    /* trim curve over V = v0 + i dv, i < n_curve */
    int n_curve;
    double v0, dv;
    double *alpha_c, *bte_c, *ble_c;
    double v_rev;
    double v_flutter;        /* [m/s] V_F of the envelope guard (inf none, NaN unknown) */
    const char *vf_source;   /* where v_flutter came from */
    double bte_ref, ble_ref; /* [1/s^2] effectiveness at v_ref */
    int has_turb;
    saw_turb_params tp;
    saw_turb turb;
    int lanes_isa; /* LANES_* instance of saw_sim_run_batch's vector code */
};

/* The instances of the vector code of saw_sim_run_batch (runtime/sim_lanes.h). */
enum { LANES_GENERIC = 0, LANES_AVX2, LANES_AVX512, LANES_N };
static const char *const lanes_isa_names[LANES_N] = {"generic", "avx2", "avx512f"};

static int lanes_isa_available(int isa)
{
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    __builtin_cpu_init();
    if (isa == LANES_AVX2)
        return __builtin_cpu_supports("avx2");
    if (isa == LANES_AVX512)
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#endif
    return isa == LANES_GENERIC;
}

const char *saw_sim_batch_kernel(const saw_sim *s)
{
    return lanes_isa_names[s->lanes_isa];
}

int saw_sim_set_batch_kernel(saw_sim *s, const char *name, saw_error *err)
{
    for (int i = 0; i < LANES_N; i++)
        if (!strcmp(name, lanes_isa_names[i]) && lanes_isa_available(i)) {
            s->lanes_isa = i;
            return SAW_OK;
        }
    return saw_error_set(err, SAW_E_INVAL,
                         "batch kernel '%s' not available on this CPU/build (generic always is)",
                         name);
}

/* ---- providers ------------------------------------------------------------------------ */

/* The table's coordinates of a wing's state: degrees and m/s. */
static void table_point(const saw_sim_wing_in *in, double x[SAW_TABLE_NAXES])
{
    x[0] = in->tef_rad / DEG;
    x[1] = in->lef_rad / DEG;
    x[2] = in->alpha_rad / DEG;
    x[3] = in->speed_m_s;
}

/* The provider's status from saw_table_interp's flags rc at x. */
static int table_status(int rc, const double x[SAW_TABLE_NAXES], saw_error *err)
{
    if (rc < 0)
        return saw_error_set(err, rc,
                             "table: query outside the grid (tef %.4g deg, lef %.4g deg, alpha "
                             "%.4g deg, V %.4g m/s) and off-grid queries are refused",
                             x[0], x[1], x[2], x[3]);
    if (rc & SAW_TABLE_BADCELL)
        return saw_error_set(err, SAW_E_DOMAIN,
                             "table: cell with a non-converged point at tef %.4g deg, lef %.4g "
                             "deg, alpha %.4g deg, V %.4g m/s",
                             x[0], x[1], x[2], x[3]);
    return SAW_OK;
}

/* The provider's outputs from saw_table_interp's flags rc and values y at x. */
static int table_outputs(int rc, const double x[SAW_TABLE_NAXES], const double *y,
                         const saw_sim_wing_in *in, saw_sim_wing_out *o, saw_error *err)
{
    int st = table_status(rc, x, err);
    if (st)
        return st;
    /* the table's derivatives are per radian (units of saw/table.h) */
    o->lift_N = y[SAW_T_LIFT];
    o->dM_dp = y[SAW_T_DM_DP];
    o->M_Nm = y[SAW_T_M] + y[SAW_T_DM_DP] * in->p_w_rad_s;
    o->dM_dtef = y[SAW_T_DM_DTEF];
    o->dM_dlef = y[SAW_T_DM_DLEF];
    o->dM_dalpha = y[SAW_T_DM_DALPHA];
    o->dlift_dalpha = y[SAW_T_DLIFT_DALPHA];
    o->flags = (rc & 0xf) ? SAW_SIM_AERO_CLAMPED : 0;
    return SAW_OK;
}

static int table_eval(void *ctx, int wing, const saw_sim_wing_in *in, saw_sim_wing_out *o,
                      saw_error *err)
{
    saw_sim_table_aero *ta = ctx;
    double x[SAW_TABLE_NAXES];
    table_point(in, x);
    double y[SAW_TABLE_NOUT];
    int rc = saw_table_interp(ta->table, &ta->cur[wing], x, y);
    return table_outputs(rc, x, y, in, o, err);
}

/* Both wings' queries at x (table_point's coordinates), as the left then the right wing's
 * table_eval make them (the right wing's query is undone if the left one fails, as if it
 * had not been made): *rc_out the flags, y the outputs. Returns the status. */
static int table_pair(saw_sim *s, const double x[2][SAW_TABLE_NAXES], double y[2][SAW_TABLE_NOUT],
                      int rc[2], saw_error *err)
{
    saw_sim_table_aero *ta = &s->tab;
    saw_table_cursor *const c[2] = {&ta->cur[0], &ta->cur[1]};
    const saw_table_cursor right = ta->cur[1];
    saw_table_interp_pair(ta->table, c, x, y, rc);
    int st = table_status(rc[0], x[0], err);
    if (st) {
        ta->cur[1] = right;
        return st;
    }
    return table_status(rc[1], x[1], err);
}

/* Both wings of a sim at once, as the left then the right wing's table_eval. */
static int table_eval2(saw_sim *s, const saw_sim_wing_in in[2], saw_sim_wing_out o[2],
                       saw_error *err)
{
    double x[2][SAW_TABLE_NAXES], y[2][SAW_TABLE_NOUT];
    int rc[2];
    table_point(&in[0], x[0]);
    table_point(&in[1], x[1]);
    int st = table_pair(s, x, y, rc, err);
    if (st)
        return st;
    table_outputs(rc[0], x[0], y[0], &in[0], &o[0], err);
    return table_outputs(rc[1], x[1], y[1], &in[1], &o[1], err);
}

static uint64_t table_counts(const void *ctx, uint64_t clamped[4], uint64_t *bad)
{
    const saw_sim_table_aero *ta = ctx;
    uint64_t q = 0;
    _Static_assert(SAW_TABLE_NAXES == 4, "a provider counts clamps on 4 axes (saw_sim_aero)");
    for (int k = 0; k < 4; k++)
        clamped[k] = ta->cur[0].clamped[k] + ta->cur[1].clamped[k];
    *bad = ta->cur[0].bad_cells + ta->cur[1].bad_cells;
    q = ta->cur[0].queries + ta->cur[1].queries;
    return q;
}

static void table_reset(void *ctx)
{
    saw_sim_table_aero *ta = ctx;
    for (int w = 0; w < 2; w++) {
        int r = ta->cur[w].refuse;
        saw_table_cursor_init(&ta->cur[w], r);
    }
}

void saw_sim_table_aero_init(saw_sim_table_aero *ta, saw_sim_aero *a, const saw_table *t,
                             int refuse_offgrid)
{
    memset(a, 0, sizeof *a);
    ta->table = t;
    saw_table_cursor_init(&ta->cur[0], refuse_offgrid);
    saw_table_cursor_init(&ta->cur[1], refuse_offgrid);
    a->eval = table_eval;
    a->ctx = ta;
    a->counts = table_counts;
    a->reset_counts = table_reset;
    const double *ax;
    int n;
    ax = saw_table_axis(t, SAW_AX_ALPHA);
    n = saw_table_axis_len(t, SAW_AX_ALPHA);
    a->alpha_min_rad = ax[0] * DEG;
    a->alpha_max_rad = ax[n - 1] * DEG;
    ax = saw_table_axis(t, SAW_AX_TEF);
    n = saw_table_axis_len(t, SAW_AX_TEF);
    a->tef_min_rad = ax[0] * DEG;
    a->tef_max_rad = ax[n - 1] * DEG;
    ax = saw_table_axis(t, SAW_AX_LEF);
    n = saw_table_axis_len(t, SAW_AX_LEF);
    a->lef_min_rad = ax[0] * DEG;
    a->lef_max_rad = ax[n - 1] * DEG;
    a->mass_kg = saw_table_attr_num(t, "mass_kg");
    a->Ixx_kgm2 = saw_table_attr_num(t, "Ixx_kgm2");
    a->rho_kg_m3 = saw_table_attr_num(t, "rho_kg_m3");
    a->span_m = saw_table_attr_num(t, "b_m");
}

static int linear_eval(void *ctx, int wing, const saw_sim_wing_in *in, saw_sim_wing_out *o,
                       saw_error *err)
{
    const saw_sim_linear_aero *la = ctx;
    double h = 0.5 * la->Ixx_kgm2;
    o->dM_dtef = h * la->Lte_per_s2;
    o->dM_dlef = h * la->Lle_per_s2;
    o->dM_dp = -h * la->Lp_per_s;
    o->M_Nm = o->dM_dtef * in->tef_rad + o->dM_dlef * in->lef_rad + o->dM_dp * in->p_w_rad_s;
    o->lift_N = 0.5 * la->mass_kg * la->g_m_s2;
    o->dM_dalpha = 0;
    o->dlift_dalpha = 0;
    o->flags = 0;
    return SAW_OK;
}

void saw_sim_linear_aero_init(saw_sim_linear_aero *la, saw_sim_aero *a, const saw_scenario *sc)
{
    memset(a, 0, sizeof *a);
    la->Lp_per_s = sc->lin_Lp_per_s;
    la->Lte_per_s2 = sc->lin_Lte_per_s2;
    la->Lle_per_s2 = sc->lin_Lle_per_s2;
    la->Ixx_kgm2 = sc->Ixx_kgm2;
    la->mass_kg = sc->mass_kg;
    la->g_m_s2 = sc->g_m_s2;
    a->eval = linear_eval;
    a->ctx = la;
    a->alpha_min_rad = -M_PI / 2;
    a->alpha_max_rad = M_PI / 2;
    a->tef_min_rad = a->tef_max_rad = a->lef_min_rad = a->lef_max_rad = NAN;
    a->mass_kg = sc->mass_kg;
    a->Ixx_kgm2 = sc->Ixx_kgm2;
    a->rho_kg_m3 = sc->rho_kg_m3;
    a->span_m = sc->turb_span_m;
}

/* ---- options ------------------------------------------------------------------------ */

void saw_sim_options_default(saw_sim_options *o)
{
    memset(o, 0, sizeof *o);
    o->strategy = -1;
    o->aero_mode = -1;
}

void saw_sim_dispersion_nominal(saw_sim_dispersion *d)
{
    d->act_tau_scale = d->ixx_scale = d->ctrl_scale = d->damp_scale = 1.0;
}

size_t saw_sim_trace_rows(const saw_scenario *sc)
{
    long n = (long)llround(sc->duration_s / sc->dt_s);
    return (size_t)(n / sc->record_every + 1);
}

/* ---- trim curve ----------------------------------------------------------------------- */

static int eval0(saw_sim *s, double alpha, double V, saw_sim_wing_out *o, saw_error *err)
{
    saw_sim_wing_in in = {0, 0, alpha, V, 0};
    return s->aero.eval(s->aero.ctx, SAW_SIM_RIGHT, &in, o, err);
}

/* alpha with 2 lift(0, 0, alpha, V) = m g: safeguarded Newton/regula falsi in the
 * provider's alpha domain, warm-started at *alpha. */
static int trim_solve(saw_sim *s, double V, double *alpha, saw_error *err)
{
    double W = s->mass_kg * s->g_m_s2;
    double a = s->aero.alpha_min_rad, b = s->aero.alpha_max_rad;
    saw_sim_wing_out o;
    int rc;
    if ((rc = eval0(s, a, V, &o, err)))
        return rc;
    double fa = 2 * o.lift_N - W;
    if ((rc = eval0(s, b, V, &o, err)))
        return rc;
    double fb = 2 * o.lift_N - W;
    if (!(fa <= 0 && fb >= 0))
        return saw_error_set(err, SAW_E_DOMAIN,
                             "trim: at V = %.4g m/s lift = weight (%.4g N) needs alpha outside "
                             "[%.4g, %.4g] deg (2 x lift there: %.4g .. %.4g N)",
                             V, W, a / DEG, b / DEG, fa + W, fb + W);
    double x = (*alpha > a && *alpha < b) ? *alpha : 0.5 * (a + b);
    for (int it = 0; it < 100; it++) {
        if ((rc = eval0(s, x, V, &o, err)))
            return rc;
        double f = 2 * o.lift_N - W;
        if (f == 0 || b - a < 1e-13)
            break;
        if (f < 0)
            a = x, fa = f;
        else
            b = x, fb = f;
        double xn = (o.dlift_dalpha > 0) ? x - f / (2 * o.dlift_dalpha) : NAN;
        if (!(xn > a && xn < b)) /* Newton left the bracket: regula falsi */
            xn = a - fa * (b - a) / (fb - fa);
        if (!(xn > a && xn < b))
            xn = 0.5 * (a + b);
        if (fabs(xn - x) < 1e-12) {
            x = xn;
            break;
        }
        x = xn;
    }
    *alpha = x;
    return SAW_OK;
}

static int curve_point(saw_sim *s, double V, double *alpha, double *bte, double *ble, double *lam_p,
                       saw_error *err)
{
    int rc;
    if (s->sc->trim_mode == SAW_TRIM_LIFT && s->mode != SAW_AEROMODE_LINEAR) {
        if ((rc = trim_solve(s, V, alpha, err)))
            return rc;
    } else {
        *alpha = s->sc->trim_alpha_rad;
    }
    saw_sim_wing_out o;
    if ((rc = eval0(s, *alpha, V, &o, err)))
        return rc;
    /* antisymmetric deflection +d left, -d right: dL/dd = dM/dd|L + dM/dd|R = 2 dM/dd */
    *bte = 2 * o.dM_dtef / s->Ixx_kgm2;
    *ble = 2 * o.dM_dlef / s->Ixx_kgm2;
    *lam_p = 2 * fabs(o.dM_dp) / s->Ixx_kgm2; /* [1/s] roll-mode rate |L_p| */
    return SAW_OK;
}

/* The flutter speed the guard compares the flight with (docs/scenario.md, [envelope]): the
 * scenario's own value, else the table's attribute, else the caller's (direct solves).
 * Under mode = strict the speed schedule itself must keep the margin, and V_F must be
 * known; gusts are checked during the run. */
static int envelope_setup(saw_sim *s, const saw_sim_options *o, saw_error *err)
{
    const saw_scenario *sc = s->sc;
    s->v_flutter = NAN;
    s->vf_source = "unknown";
    double tv = s->mode == SAW_AEROMODE_TABLE && o->table
                    ? saw_table_attr_num(o->table, "flutter_speed_m_s")
                    : NAN;
    if (!isnan(sc->env_flutter_m_s))
        s->v_flutter = sc->env_flutter_m_s, s->vf_source = "scenario";
    else if (tv > 0)
        s->v_flutter = tv, s->vf_source = "table";
    else if (o->flutter_speed_m_s > 0)
        s->v_flutter = o->flutter_speed_m_s, s->vf_source = "options";
    if (!sc->env_strict)
        return SAW_OK;
    if (isnan(s->v_flutter))
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: [envelope] mode = strict, but no flutter speed is known (the "
                             "table has no flutter_speed_m_s; give [envelope] flutter_speed_m_s)",
                             sc->path);
    double vmin, vmax;
    saw_scenario_speed_range(sc, &vmin, &vmax);
    if (vmax * sc->env_margin > s->v_flutter)
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: the speed schedule reaches %.2f m/s, more than V_F / margin = "
                             "%.2f / %.3g = %.2f m/s ([envelope] mode = strict)",
                             sc->path, vmax, s->v_flutter, sc->env_margin,
                             s->v_flutter / sc->env_margin);
    return SAW_OK;
}

double saw_sim_flutter_speed(const saw_sim *s, const char **source)
{
    if (source)
        *source = s->vf_source;
    return s->v_flutter;
}

/* The RK4 step must resolve the model's fastest time constant tau: the actuator lag, the
 * PID's derivative filter and the roll mode 1/|L_p| at the fastest point of the trim
 * curve. RK4 on y' = -y/tau is stable for dt < 2.785 tau; a step beyond 2.5 tau (a margin
 * for the coupling of the modes) gives a numerically meaningless run and is refused
 * rather than reported. Accuracy needs less: at dt = tau one step gives 0.375 against
 * e^-1 = 0.368 (docs/reliability.md section 4). */
static int check_step(const saw_sim *s, double lam_max, saw_error *err)
{
    const saw_scenario *sc = s->sc;
    double tau = INFINITY;
    const char *what = "";
    if (sc->act_tau_s > 0 && sc->act_tau_s < tau)
        tau = sc->act_tau_s, what = "the actuator lag actuator.tau_s";
    if (sc->tau_d_s < tau)
        tau = sc->tau_d_s, what = "the derivative filter controller.tau_d_s";
    if (lam_max > 0 && 1 / lam_max < tau)
        tau = 1 / lam_max, what = "the roll mode 1/|L_p|";
    if (sc->dt_s > 2.5 * tau)
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: sim.dt_s = %g s does not resolve %s = %.3g s (RK4 is unstable "
                             "beyond 2.79 tau); use dt_s <= %.3g (<= %.3g for 2 %% accuracy)",
                             sc->path, sc->dt_s, what, tau, 2.5 * tau, tau);
    return SAW_OK;
}

static void curve_at(const saw_sim *s, double V, double *alpha, double *bte, double *ble)
{
    double u = (V - s->v0) / s->dv;
    if (!(u >= 0)) /* clamped as a double first: V may be anything the state reaches */
        u = 0;
    if (u > s->n_curve - 1)
        u = s->n_curve - 1;
    int i = (int)u; /* u >= 0 here: the truncation is floor */
    if (i > s->n_curve - 2)
        i = s->n_curve - 2;
    double f = u - i;
    *alpha = s->alpha_c[i] + f * (s->alpha_c[i + 1] - s->alpha_c[i]);
    *bte = s->bte_c[i] + f * (s->bte_c[i + 1] - s->bte_c[i]);
    *ble = s->ble_c[i] + f * (s->ble_c[i + 1] - s->ble_c[i]);
}

void saw_sim_trim_at(const saw_sim *s, double v, double *alpha, double *bte, double *ble)
{
    curve_at(s, v, alpha, bte, ble);
}

/* ---- create ---------------------------------------------------------------------------- */

void saw_sim_free(saw_sim *s)
{
    if (!s)
        return;
    free(s->alpha_c);
    free(s);
}

static double pick(double scenario_value, double provider_value)
{
    return isnan(scenario_value) ? provider_value : scenario_value;
}

/* The aerodynamic provider of the chosen mode (its constants from the table for the linear
 * mode when the scenario has none). */
static void init_aero(saw_sim *s, const saw_scenario *sc, const saw_sim_options *o, int mode)
{
    if (mode == SAW_AEROMODE_TABLE)
        saw_sim_table_aero_init(&s->tab, &s->aero, o->table, sc->refuse_offgrid);
    else if (mode == SAW_AEROMODE_LINEAR) {
        saw_sim_linear_aero_init(&s->lin, &s->aero, sc);
        if (o && o->table) { /* constants from the table when the scenario has none */
            if (isnan(s->lin.Ixx_kgm2))
                s->lin.Ixx_kgm2 = saw_table_attr_num(o->table, "Ixx_kgm2");
            if (isnan(s->lin.mass_kg))
                s->lin.mass_kg = saw_table_attr_num(o->table, "mass_kg");
            s->aero.Ixx_kgm2 = s->lin.Ixx_kgm2;
            s->aero.mass_kg = s->lin.mass_kg;
            s->aero.rho_kg_m3 = pick(sc->rho_kg_m3, saw_table_attr_num(o->table, "rho_kg_m3"));
            s->aero.span_m = pick(sc->turb_span_m, saw_table_attr_num(o->table, "b_m"));
        }
    } else
        s->aero = *o->aero;
}

/* The aircraft constants (the scenario's, else the provider's), checked. */
static int set_constants(saw_sim *s, const saw_scenario *sc, int mode, saw_error *err)
{
    int rc = SAW_OK;
    s->mass_kg = pick(sc->mass_kg, s->aero.mass_kg);
    s->Ixx_kgm2 = pick(sc->Ixx_kgm2, s->aero.Ixx_kgm2);
    s->rho_kg_m3 = pick(sc->rho_kg_m3, s->aero.rho_kg_m3);
    s->span_m = pick(sc->turb_span_m, s->aero.span_m);
    s->g_m_s2 = sc->g_m_s2;
    if (mode == SAW_AEROMODE_LINEAR) {
        s->lin.Ixx_kgm2 = s->Ixx_kgm2;
        s->lin.mass_kg = s->mass_kg;
    }
    if (!(s->Ixx_kgm2 > 0) || !isfinite(s->Ixx_kgm2))
        rc = saw_error_set(err, SAW_E_INVAL, "%s: aircraft.Ixx_kgm2: required (not in the %s)",
                           sc->path, mode == SAW_AEROMODE_LINEAR ? "scenario" : "table");
    else if (!(s->rho_kg_m3 > 0) || !isfinite(s->rho_kg_m3))
        rc = saw_error_set(err, SAW_E_INVAL, "%s: aircraft.rho_kg_m3: required", sc->path);
    else if (sc->trim_mode == SAW_TRIM_LIFT && mode != SAW_AEROMODE_LINEAR &&
             !(s->mass_kg > 0 && isfinite(s->mass_kg)))
        rc = saw_error_set(err, SAW_E_INVAL, "%s: aircraft.mass_kg: required for trim.mode = lift",
                           sc->path);
    return rc;
}

/* Surface authorities and the reference dynamic pressure / speed. */
static void set_reference(saw_sim *s, const saw_scenario *sc)
{
    s->A_te = fmin(sc->te_max_rad, -sc->te_min_rad);
    s->A_le = fmin(sc->le_max_rad, -sc->le_min_rad);
    if (!isnan(sc->q_ref_Pa)) {
        s->q_ref_Pa = sc->q_ref_Pa;
        s->v_ref_m_s = sqrt(2 * sc->q_ref_Pa / s->rho_kg_m3);
    } else {
        s->v_ref_m_s = isnan(sc->v_ref_m_s) ? sc->v_initial_m_s : sc->v_ref_m_s;
        s->q_ref_Pa = 0.5 * s->rho_kg_m3 * s->v_ref_m_s * s->v_ref_m_s;
    }
}

/* The trim curve over the schedule's speeds and v_ref, one dv beyond each end; *lam_max:
 * the largest closed-loop eigenvalue magnitude along it (for the step check). */
static int build_trim_curve(saw_sim *s, const saw_scenario *sc, double *lam_max, saw_error *err)
{
    int rc;
    double vmin, vmax;
    saw_scenario_speed_range(sc, &vmin, &vmax);
    vmin = fmin(vmin, s->v_ref_m_s);
    vmax = fmax(vmax, s->v_ref_m_s);
    s->dv = sc->trim_dv_m_s;
    s->v0 = fmax(vmin - s->dv, 0.5 * vmin);
    /* The count is checked as a double: a tiny dv or a huge speed must not overflow int. */
    double n_curve = ceil((vmax + s->dv - s->v0) / s->dv) + 1;
    if (!(n_curve <= 1e6))
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: trim.dv_m_s: %g over the speeds %g..%g m/s gives more than "
                             "1e6 trim points",
                             sc->path, s->dv, vmin, vmax);
    s->n_curve = n_curve < 2 ? 2 : (int)n_curve;
    s->alpha_c = malloc(3 * (size_t)s->n_curve * sizeof(double));
    if (!s->alpha_c)
        return saw_error_set(err, SAW_E_NOMEM, "sim: out of memory");
    s->bte_c = s->alpha_c + s->n_curve;
    s->ble_c = s->bte_c + s->n_curve;
    double alpha = 0.5 * (s->aero.alpha_min_rad + s->aero.alpha_max_rad);
    *lam_max = 0;
    for (int i = 0; i < s->n_curve; i++) {
        double V = s->v0 + i * s->dv, lam = 0;
        if ((rc = curve_point(s, V, &alpha, &s->bte_c[i], &s->ble_c[i], &lam, err)))
            return rc;
        s->alpha_c[i] = alpha;
        *lam_max = fmax(*lam_max, lam);
    }
    return SAW_OK;
}

/* TE reversal speed: first + to - change of the TE effectiveness along the curve. */
static void find_reversal(saw_sim *s)
{
    s->v_rev = NAN;
    for (int i = 0; i + 1 < s->n_curve; i++)
        if (s->bte_c[i] > 0 && s->bte_c[i + 1] <= 0) {
            double f = s->bte_c[i] / (s->bte_c[i] - s->bte_c[i + 1]);
            s->v_rev = s->v0 + (i + f) * s->dv;
            break;
        }
}

/* The effectiveness at v_ref, which the strategy divides by: nonzero. */
static int reference_effectiveness(saw_sim *s, const saw_scenario *sc, int strategy, saw_error *err)
{
    double a_ref;
    curve_at(s, s->v_ref_m_s, &a_ref, &s->bte_ref, &s->ble_ref);
    if ((strategy == SAW_STRAT_TE || strategy == SAW_STRAT_TE_REVERSAL) && s->bte_ref == 0)
        return saw_error_set(err, SAW_E_DOMAIN, "%s: TE effectiveness is 0 at v_ref = %.4g m/s",
                             sc->path, s->v_ref_m_s);
    if (strategy == SAW_STRAT_LE && s->ble_ref == 0)
        return saw_error_set(err, SAW_E_DOMAIN, "%s: LE effectiveness is 0 at v_ref = %.4g m/s",
                             sc->path, s->v_ref_m_s);
    return SAW_OK;
}

/* The turbulence parameters, checked by computing the spectrum once. */
static int setup_turbulence(saw_sim *s, const saw_scenario *sc, saw_error *err)
{
    int rc;
    s->has_turb = sc->w20_m_s > 0 || sc->n_gust > 0;
    if (!s->has_turb)
        return SAW_OK;
    saw_turb_params_default(&s->tp);
    s->tp.w20_m_s = sc->w20_m_s;
    s->tp.height_m = sc->turb_height_m;
    s->tp.span_m = s->span_m;
    s->tp.dt_s = sc->dt_s;
    saw_turb_spec spec;
    if (!(s->span_m > 0))
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: turbulence.span_m: required (no span in "
                             "the table)",
                             sc->path);
    if ((rc = saw_turb_spec_compute(&s->tp, &spec, err))) {
        saw_error_prefix(err, "%s: turbulence", sc->path);
        return rc;
    }
    return SAW_OK;
}

int saw_sim_create(saw_sim **out, const saw_scenario *sc, const saw_sim_options *o, saw_error *err)
{
    *out = NULL;
    int strategy = (o && o->strategy >= 0) ? o->strategy : sc->strategy;
    int mode = (o && o->aero_mode >= 0) ? o->aero_mode : sc->aero;
    if (strategy < 0 || strategy >= SAW_STRAT_N)
        return saw_error_set(err, SAW_E_INVAL, "sim: unknown strategy %d", strategy);
    if (mode < 0 || mode >= SAW_AEROMODE_N)
        return saw_error_set(err, SAW_E_INVAL, "sim: unknown aero mode %d", mode);
    if (mode == SAW_AEROMODE_TABLE && !(o && o->table))
        return saw_error_set(err, SAW_E_INVAL, "sim: aero = table needs a table (--tables)");
    if (mode == SAW_AEROMODE_DIRECT && !(o && o->aero))
        return saw_error_set(err, SAW_E_INVAL,
                             "sim: aero = direct needs the direct solver (--config)");
    /* Cache-line aligned and padded: Monte Carlo threads each step their own sim, and two
     * sims sharing a line (one's turbulence state, the next one's cursors) would bounce it
     * between the cores at every step (false sharing). */
    const size_t line = 64, size = (sizeof(saw_sim) + line - 1) / line * line;
    saw_sim *s = aligned_alloc(line, size);
    if (!s)
        return saw_error_set(err, SAW_E_NOMEM, "sim: out of memory");
    memset(s, 0, size);
    s->sc = sc;
    s->stop = o ? o->stop : NULL;
    s->strategy = strategy;
    s->mode = mode;
    /* auto: the tables and direct solves once per step, expanded to first order in the
     * step (on the paper run this differs from per-stage lookups by 4e-4 deg/s RMS in
     * p(t), max 8e-3, at a quarter of the lookups); the linear provider per stage, so the
     * closed loop is integrated by plain RK4 (the eq. (8)-(9) order test). */
    s->per_step = sc->aero_eval == SAW_EVAL_STEP ||
                  (sc->aero_eval == SAW_EVAL_AUTO && mode != SAW_AEROMODE_LINEAR);
    for (int i = LANES_N - 1; i >= 0; i--)
        if (lanes_isa_available(i)) {
            s->lanes_isa = i;
            break;
        }
    init_aero(s, sc, o, mode);

    int rc;
    double lam_max = 0;
    if ((rc = set_constants(s, sc, mode, err)))
        goto fail;
    set_reference(s, sc);
    if ((rc = build_trim_curve(s, sc, &lam_max, err)))
        goto fail;
    if ((rc = check_step(s, lam_max, err)))
        goto fail;
    if ((rc = envelope_setup(s, o, err)))
        goto fail;
    assert(s->n_curve >= 2 && s->dv > 0); /* curve_at's segment */
    find_reversal(s);
    if ((rc = reference_effectiveness(s, sc, strategy, err)) || (rc = setup_turbulence(s, sc, err)))
        goto fail;
    if (s->aero.reset_counts)
        s->aero.reset_counts(s->aero.ctx);
    *out = s;
    return SAW_OK;
fail:
    saw_sim_free(s);
    return rc;
}

double saw_sim_te_reversal_speed(const saw_sim *s)
{
    return s->v_rev;
}
int saw_sim_strategy(const saw_sim *s)
{
    return s->strategy;
}
int saw_sim_aero_mode(const saw_sim *s)
{
    return s->mode;
}

/* ---- one run --------------------------------------------------------------------------- */

/* Inputs that depend on time (three distinct times per RK4 step) and the held gusts. */
typedef struct tinput {
    double t, Vs, alpha_trim, p_ref, bte_c, ble_c; /* time only (p_ref [rad/s]) */
    double Vair, alpha, q, sched;                  /* also the gust sample */
} tinput;

/* What stays fixed over one step. */
typedef struct hold {
    double ug, wg, pg;             /* gusts */
    double bte, ble;               /* [1/s^2] current effectiveness (tables, state) */
    double tau, ixx;               /* dispersed actuator lag, inertia */
    double inv_tau, inv_ixx;       /* their reciprocals (0 for ideal actuators) */
    double inv_tau_d, inv_tt;      /* 1/tau_d_s, 1/tt_s: no division in the derivative */
    double inv_Ixx_nom;            /* 1 / nominal I_xx (the strategies' effectiveness) */
    double ctrl_scale, damp_scale; /* dispersion scales of control moment and damping */
    saw_sim_wing_in base_in[2];    /* per-step aero: linearization point */
    saw_sim_wing_out base[2];
    /* allocate: the terms of allocate2 that depend on bte, ble alone (allocate_setup) */
    double a_B0w, a_B1w, a_S, a_S0, a_S1;
} hold;

/* Outputs of one derivative evaluation. */
typedef struct aux {
    double cmd[4];  /* surface commands [rad] */
    double defl[4]; /* surface deflections used [rad] */
    double L_Nm;
    double bte_w, ble_w; /* per-wing sums 2 dM/dd / Ixx at this state */
    int sat;
} aux;

/* The part of tinput that depends on t alone (the speed schedule, its trim curve and the
 * reference); the end of one step is the start of the next, so it is computed once. The
 * run's cursor c finds the scenario's pieces without a search. */
static void time_base(const saw_sim *s, saw_scenario_cursor *c, double t, tinput *ti)
{
    ti->t = t;
    ti->Vs = saw_scenario_speed_at(s->sc, c, t);
    curve_at(s, ti->Vs, &ti->alpha_trim, &ti->bte_c, &ti->ble_c);
    ti->p_ref = saw_scenario_ref_at(s->sc, c, t);
}

/* The part that depends on the gusts held over the step. */
static void time_gust(const saw_sim *s, const hold *h, tinput *ti)
{
    if (s->has_turb) {
        ti->Vair = ti->Vs - h->ug;
        if (ti->Vair < 1.0)
            ti->Vair = 1.0;
        ti->alpha = ti->alpha_trim - h->wg / ti->Vair;
    } else { /* zero gusts: V - 0 is V and a - 0/V is a, bit for bit (V >= 1 > 0) */
        ti->Vair = ti->Vs < 1.0 ? 1.0 : ti->Vs;
        ti->alpha = ti->alpha_trim;
    }
    ti->q = 0.5 * s->rho_kg_m3 * ti->Vair * ti->Vair;
    double k = s->sc->schedule_k;
    if (s->strategy != SAW_STRAT_TE && s->strategy != SAW_STRAT_LE)
        ti->sched = 1.0; /* read by the scheduled strategies alone (split_demand) */
    else
        ti->sched = k == 0 ? 1.0 : k == 1 ? ti->q / s->q_ref_Pa : pow(ti->q / s->q_ref_Pa, k);
}

static inline double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* libm's fmax and fmin, inline (the calls cost more than the comparisons): the other operand
 * when one is NaN, else x > y ? x : y (x < y ? x : y), the x86 libm's maxsd (minsd) result,
 * equal zeros included -- the selections of the batches' vector code (sim_lanes.h). */
static inline double fmax_libm(double x, double y)
{
    return y != y ? x : x != x ? y : x > y ? x : y;
}

static inline double fmin_libm(double x, double y)
{
    return y != y ? x : x != x ? y : x < y ? x : y;
}

/* The terms of allocate2 that depend on the effectiveness B = (bte, ble) alone, which is
 * held over a step: computed once per step instead of at every stage, the same operations
 * (S of the first pass one term at a time from 0, S of the second the remaining term). */
static void allocate_setup(const saw_scenario *sc, hold *h)
{
    const double t0 = h->bte * h->bte / sc->w_te, t1 = h->ble * h->ble / sc->w_le;
    h->a_B0w = h->bte / sc->w_te;
    h->a_B1w = h->ble / sc->w_le;
    h->a_S0 = 0.0 + t0;
    h->a_S1 = 0.0 + t1;
    h->a_S = h->a_S0 + t1;
}

/* Least-norm split of v over TE (0) and LE (1) with the held effectiveness (bte, ble),
 * weights w and limits A0, A1 > 0: minimise w0 d0^2 + w1 d1^2 subject to bte d0 + ble d1 = v;
 * a surface past its limit (the one furthest past, |d|/A) is fixed there and the other one
 * takes the rest, within its own limit. Returns the achieved v. A ratio |d|/A > 1 is tested
 * as |d| > A: for positive A the two agree exactly (|d| > A means |d| >= A (1 + 2^-52), whose
 * quotient rounds above 1), so the quotients are formed only to rank two surfaces that are
 * both past their limits. */
static inline __attribute__((always_inline)) double allocate2(const hold *h, double v, double A0,
                                                              double A1, double *d0p, double *d1p)
{
    double d0 = 0, d1 = 0;
    if (h->a_S > 0) {
        d0 = h->a_B0w * v / h->a_S;
        d1 = h->a_B1w * v / h->a_S;
        const int past0 = fabs(d0) > A0, past1 = fabs(d1) > A1;
        if (past1 && (!past0 || fabs(d1) / A1 > fabs(d0) / A0)) {
            d1 = d1 > 0 ? A1 : -A1; /* LE fixed: TE takes the rest */
            if (h->a_S0 > 0) {
                d0 = h->a_B0w * (v - h->ble * d1) / h->a_S0;
                if (fabs(d0) > A0)
                    d0 = d0 > 0 ? A0 : -A0;
            } else {
                d0 = clampd(d0, -A0, A0);
            }
        } else if (past0) {
            d0 = d0 > 0 ? A0 : -A0; /* TE fixed: LE takes the rest */
            if (h->a_S1 > 0) {
                d1 = h->a_B1w * (v - h->bte * d0) / h->a_S1;
                if (fabs(d1) > A1)
                    d1 = d1 > 0 ? A1 : -A1;
            } else {
                d1 = clampd(d1, -A1, A1);
            }
        }
    }
    /* each d is within its limits now (or NaN), where a final clamp to them is the identity */
    *d0p = d0;
    *d1p = d1;
    return h->bte * d0 + h->ble * d1;
}

/* The PID law, derivative filtered: xf' = (y - xf)/tau_d, dy/dt ~ (y - xf)/tau_d. Returns
 * the demanded moment per inertia v; *ydot: the filter state's rate. */
static inline __attribute__((always_inline)) double
pid_demand(const saw_scenario *sc, const hold *h, const double *x, double p, double e, double *ydot)
{
    double y = sc->deriv_on == SAW_DERIV_ERROR ? e : p;
    *ydot = (y - x[X_F]) * h->inv_tau_d;
    double D = sc->deriv_on == SAW_DERIV_ERROR ? sc->kd * *ydot : -sc->kd * *ydot;
    return sc->kp_per_s * e + x[X_I] + D;
}

/* The strategy: v -> antisymmetric deflections *dte, *dle; returns the achieved v. */
static inline __attribute__((always_inline)) double
split_demand(const saw_sim *s, const hold *h, const tinput *ti, double v, double *dte, double *dle)
{
    const saw_scenario *sc = s->sc;
    double vach = 0;
    *dte = *dle = 0;
    switch (s->strategy) {
    case SAW_STRAT_TE: {
        double B = s->bte_ref * ti->sched;
        *dte = clampd(v / B, -s->A_te, s->A_te);
        vach = B * *dte;
        break;
    }
    case SAW_STRAT_LE: {
        double B = s->ble_ref * ti->sched;
        *dle = clampd(v / B, -s->A_le, s->A_le);
        vach = B * *dle;
        break;
    }
    case SAW_STRAT_TE_REVERSAL: {
        double mag = fmax_libm(fabs(ti->bte_c), sc->eff_floor * fabs(s->bte_ref));
        double B = ti->bte_c >= 0 ? mag : -mag;
        *dte = clampd(v / B, -s->A_te, s->A_te);
        vach = B * *dte;
        break;
    }
    default:
        vach = allocate2(h, v, s->A_te, s->A_le, dte, dle);
        break;
    }
    return vach;
}

/* Anti-windup of the integral (output units): I' = Ki e (+ (v_ach - v)/Tt). */
static inline __attribute__((always_inline)) double
integral_rate(const saw_scenario *sc, const hold *h, double e, double v, double vach)
{
    double Idot = sc->ki_per_s2 * e;
    if (sc->ki_per_s2 == 0) /* no integral action: nothing to wind up or unwind */
        Idot = 0;
    else if (sc->antiwindup == SAW_AW_BACKCALC)
        Idot += (vach - v) * h->inv_tt;
    else if (sc->antiwindup == SAW_AW_CLAMP && vach != v && Idot * v > 0)
        Idot = 0;
    return Idot;
}

/* Actuators: command per surface (left +d, right -d), lag + rate limit. */
static inline __attribute__((always_inline)) void actuators(const saw_scenario *sc, const hold *h,
                                                            const double *x, double dte, double dle,
                                                            double *dx, aux *ax)
{
    /* the position limits: split_demand keeps dte within +-A_te, A_te = min(te_max, -te_min),
     * and dle within +-A_le, so each command is within its surface's [min, max] already and
     * the clamp to it would return it unchanged */
    ax->cmd[0] = dte;
    ax->cmd[1] = -dte;
    ax->cmd[2] = dle;
    ax->cmd[3] = -dle;
    if (h->tau > 0) {
        const double rmax = sc->act_rate_rad_s, inv_tau = h->inv_tau;
#pragma GCC unroll 4
        for (int i = 0; i < 4; i++) {
            ax->defl[i] = x[X_TEL + i];
            double rate = (ax->cmd[i] - ax->defl[i]) * inv_tau;
            dx[X_TEL + i] = clampd(rate, -rmax, rmax);
        }
    } else {
#pragma GCC unroll 4
        for (int i = 0; i < 4; i++) {
            ax->defl[i] = ax->cmd[i];
            dx[X_TEL + i] = 0;
        }
    }
}

/* Aerodynamics of each wing: the right wing sees p - p_g, the left its mirror; per step
 * (per_step, a constant where it is inlined), the step's linearization, else the provider.
 * Sets ax's roll moment and effectiveness. */
static inline __attribute__((always_inline)) int wing_moments(saw_sim *s, const hold *h,
                                                              const tinput *ti, double p, aux *ax,
                                                              saw_error *err, const int per_step)
{
    double pr = p - h->pg;
    saw_sim_wing_in in[2] = {
        {ax->defl[0], ax->defl[2], ti->alpha, ti->Vair, -pr},
        {ax->defl[1], ax->defl[3], ti->alpha, ti->Vair, pr},
    };
    saw_sim_wing_out o[2];
#pragma GCC unroll 2
    for (int w = 0; w < 2; w++) {
        if (per_step) {
            const saw_sim_wing_out *b = &h->base[w];
            const saw_sim_wing_in *bi = &h->base_in[w];
            o[w].dM_dtef = b->dM_dtef;
            o[w].dM_dlef = b->dM_dlef;
            o[w].dM_dp = b->dM_dp;
            o[w].M_Nm = b->M_Nm + b->dM_dtef * (in[w].tef_rad - bi->tef_rad) +
                        b->dM_dlef * (in[w].lef_rad - bi->lef_rad) +
                        b->dM_dp * (in[w].p_w_rad_s - bi->p_w_rad_s) +
                        b->dM_dalpha * (in[w].alpha_rad - bi->alpha_rad);
        } else {
            int rc = s->aero.eval(s->aero.ctx, w, &in[w], &o[w], err);
            if (rc)
                return rc;
        }
    }
    double Mw[2];
#pragma GCC unroll 2
    for (int w = 0; w < 2; w++) {
        double damp = o[w].dM_dp * in[w].p_w_rad_s;
        Mw[w] = h->ctrl_scale * (o[w].M_Nm - damp) + h->damp_scale * damp;
    }
    ax->L_Nm = Mw[SAW_SIM_LEFT] - Mw[SAW_SIM_RIGHT];
    ax->bte_w = (o[0].dM_dtef + o[1].dM_dtef) * h->inv_Ixx_nom;
    ax->ble_w = (o[0].dM_dlef + o[1].dM_dlef) * h->inv_Ixx_nom;
    return SAW_OK;
}

/* The state derivative dx at (t, x): control law, actuators, wing moments, then the roll
 * (and lateral) dynamics. Inlined where it is called, with per_step a constant there, so
 * that what a caller does not read of ax is not computed. */
static inline __attribute__((always_inline)) int deriv(saw_sim *s, const hold *h, const tinput *ti,
                                                       const double *x, double *dx, aux *ax,
                                                       saw_error *err, const int per_step)
{
    const saw_scenario *sc = s->sc;
    double p = x[X_P];
    double e = ti->p_ref - p;
    double ydot, dte, dle;
    double v = pid_demand(sc, h, x, p, e, &ydot);
    double vach = split_demand(s, h, ti, v, &dte, &dle);
    ax->sat = fabs(dte) >= s->A_te * (1 - 1e-12) || fabs(dle) >= s->A_le * (1 - 1e-12);
    dx[X_I] = integral_rate(sc, h, e, v, vach);
    dx[X_F] = ydot;
    actuators(sc, h, x, dte, dle, dx, ax);
    int rc = wing_moments(s, h, ti, p, ax, err, per_step);
    if (rc)
        return rc;

    /* roll dynamics, eq. (4)/(6)-(7): Ixx p' = L (+ Ixz r' and the beta, r terms) */
    double pdot = ax->L_Nm * h->inv_ixx;
    if (sc->lat_enabled) {
        double beta = x[X_BETA], r_yaw = x[X_R]; /* [rad], [rad/s] */
        double rdot = sc->N_beta_per_s2 * beta + sc->N_r_per_s * r_yaw + sc->N_p_per_s * p;
        dx[X_R] = rdot;
        /* small-angle side-slip equation: beta' = Y_beta beta - r + (g/V) phi */
        dx[X_BETA] = sc->Y_beta_per_s * beta - r_yaw + s->g_m_s2 / ti->Vair * x[X_PHI];
        pdot += sc->L_beta_per_s2 * beta + sc->L_r_per_s * r_yaw + sc->ixz_over_ixx * rdot;
    } else {
        dx[X_R] = dx[X_BETA] = 0;
    }
    dx[X_P] = pdot;
    dx[X_PHI] = p;
    return SAW_OK;
}

/* The table's queries of both wings at the inputs h->base_in (one pair call), into the step's
 * linearization h->base: table_eval's outputs of each wing. */
static int base_table(saw_sim *s, hold *h, saw_error *err)
{
    const saw_sim_wing_in *in = h->base_in;
    const double a = in[0].alpha_rad / DEG; /* the same for both wings */
    const double x[2][SAW_TABLE_NAXES] = {
        {in[0].tef_rad / DEG, in[0].lef_rad / DEG, a, in[0].speed_m_s},
        {in[1].tef_rad / DEG, in[1].lef_rad / DEG, a, in[1].speed_m_s}};
    double y[2][SAW_TABLE_NOUT];
    int rc[2];
    int st = table_pair(s, x, y, rc, err);
    if (st)
        return st;
    for (int w = 0; w < 2; w++) {
        saw_sim_wing_out *o = &h->base[w];
        o->lift_N = y[w][SAW_T_LIFT];
        o->dM_dp = y[w][SAW_T_DM_DP];
        o->M_Nm = y[w][SAW_T_M] + y[w][SAW_T_DM_DP] * in[w].p_w_rad_s;
        o->dM_dtef = y[w][SAW_T_DM_DTEF];
        o->dM_dlef = y[w][SAW_T_DM_DLEF];
        o->dM_dalpha = y[w][SAW_T_DM_DALPHA];
        o->dlift_dalpha = y[w][SAW_T_DLIFT_DALPHA];
        o->flags = (rc[w] & 0xf) ? SAW_SIM_AERO_CLAMPED : 0;
    }
    return SAW_OK;
}

/* Per-step aero linearization at the step's start state (commands from hold's B). */
static int base_eval(saw_sim *s, hold *h, const tinput *ti, const double *x, saw_error *err)
{
    /* the surfaces at t_n: the actuator states, or for ideal actuators the commands, which
     * need the control law (the derivative's; its moments are not read) */
    double defl[4];
    if (h->tau > 0) {
        for (int i = 0; i < 4; i++)
            defl[i] = x[X_TEL + i];
    } else {
        double dx[NX];
        aux ax;
        memset(h->base, 0, sizeof h->base);
        memset(h->base_in, 0, sizeof h->base_in);
        deriv(s, h, ti, x, dx, &ax, err, 1);
        memcpy(defl, ax.defl, sizeof defl);
    }
    /* written field by field where they are read (a copy of a struct just written would
     * read it back wider than it was stored) */
    const double pr = x[X_P] - h->pg;
    for (int w = 0; w < 2; w++) {
        saw_sim_wing_in *in = &h->base_in[w];
        in->tef_rad = defl[w];
        in->lef_rad = defl[2 + w];
        in->alpha_rad = ti->alpha;
        in->speed_m_s = ti->Vair;
        in->p_w_rad_s = w == SAW_SIM_LEFT ? -pr : pr;
    }
    if (s->aero.eval == table_eval && s->aero.ctx == &s->tab)
        return base_table(s, h, err);
    for (int w = 0; w < 2; w++) {
        int rc = s->aero.eval(s->aero.ctx, w, &h->base_in[w], &h->base[w], err);
        if (rc)
            return rc;
    }
    return SAW_OK;
}

typedef struct wstate {
    int idx;         /* current window, -1 before the first */
    double last_out; /* time of the last sample outside the band */
    double last_t;
    int nsamp;
} wstate;

static void window_close(const saw_scenario *sc, saw_sim_metrics *m, wstate *ws, double dt)
{
    if (ws->idx < 0)
        return;
    saw_sim_window *w = &m->win[ws->idx];
    if (ws->last_out < w->t0_s)
        w->settle_s = 0;
    else if (ws->last_out >= ws->last_t && ws->nsamp > 1)
        w->settle_s = INFINITY;
    else
        w->settle_s = ws->last_out + dt - w->t0_s;
    w->tracked = w->settle_s <= sc->req_settle_s;
    if (w->tracked)
        m->n_tracked++;
    if (!(w->settle_s <= m->settle_worst_s))
        m->settle_worst_s = w->settle_s;
    w->te_authority = !(w->rev_margin < sc->req_te_margin);
}

/* Windows: the reference steps with a non-zero jump inside [0, duration). */
static void setup_windows(const saw_scenario *sc, saw_sim_metrics *m)
{
    for (int i = 0; i < sc->n_level && m->n_windows < SAW_SIM_MAX_WINDOWS; i++) {
        const saw_scn_level *L = &sc->level[i];
        if (!L->is_step || L->jump_rad_s == 0 || L->t0_s >= sc->duration_s)
            continue;
        saw_sim_window *w = &m->win[m->n_windows++];
        w->t0_s = L->t0_s;
        w->jump_deg_s = L->jump_rad_s / DEG;
        w->v_min_m_s = INFINITY;
        w->v_max_m_s = -INFINITY;
        w->rev_margin = INFINITY;
        w->max_err_after_deg_s = 0;
    }
    for (int i = 0; i < m->n_windows; i++)
        m->win[i].t1_s = i + 1 < m->n_windows ? m->win[i + 1].t0_s : sc->duration_s;
}

/* The run's turbulence stream (seed, run) and the scenario's discrete gusts. */
static int start_turbulence(saw_sim *s, uint64_t seed, uint64_t run, saw_error *err)
{
    const saw_scenario *sc = s->sc;
    int rc;
    if ((rc = saw_turb_init(&s->turb, &s->tp, seed, run, err)))
        return rc;
    _Static_assert(SAW_SCN_MAX_GUST == SAW_TURB_MAX_GUSTS,
                   "every gust a scenario may hold fits in the turbulence state");
    for (int i = 0; i < sc->n_gust; i++) {
        const saw_scn_gust *g = &sc->gust[i];
        saw_turb_gust tg = {g->t0_s, g->length_m, g->u_m_s, g->w_m_s, g->p_rad_s, g->ramp_down};
        if ((rc = saw_turb_add_gust(&s->turb, &tg, err)))
            return rc;
    }
    return SAW_OK;
}

/* The run's dispersed constants and the initial effectiveness: the trim curve at t = 0
 * (zero deflections). */
static void init_hold(const saw_sim *s, const saw_sim_dispersion *disp, hold *h)
{
    const saw_scenario *sc = s->sc;
    memset(h, 0, sizeof *h);
    h->tau = sc->act_tau_s * disp->act_tau_scale;
    h->ixx = s->Ixx_kgm2 * disp->ixx_scale;
    h->inv_tau = h->tau > 0 ? 1 / h->tau : 0;
    h->inv_ixx = 1 / h->ixx;
    h->inv_tau_d = 1 / sc->tau_d_s;
    h->inv_tt = 1 / sc->tt_s;
    h->inv_Ixx_nom = 1 / s->Ixx_kgm2;
    h->ctrl_scale = disp->ctrl_scale;
    h->damp_scale = disp->damp_scale;
    double a;
    curve_at(s, saw_scenario_speed(sc, 0), &a, &h->bte, &h->ble);
}

/* The largest |p|, |TE| and |LE| deflections of a run so far [rad]: the metrics in degrees
 * are these over DEG at the end. The same numbers as the largest of the quotients: x -> x /
 * DEG rounded is non-decreasing, so the largest quotient is the quotient of the largest. */
typedef struct rad_max {
    double p, tef, lef;
} rad_max;

/* The metrics of the sample at t_n = t (state x, derivative outputs ax). */
static inline void sample_metrics(const saw_sim *s, saw_sim_metrics *m, wstate *ws, rad_max *mx,
                                  const tinput *t0, const double *x, const aux *ax, double t,
                                  int last, double dt, double *sum_e2)
{
    const saw_scenario *sc = s->sc;
    double e = t0->p_ref - x[X_P];
    double edeg = fabs(e) / DEG;
    *sum_e2 += edeg * edeg;
    if (edeg > m->max_err_deg_s)
        m->max_err_deg_s = edeg;
    if (fabs(x[X_P]) > mx->p)
        mx->p = fabs(x[X_P]);
    m->v_peak_m_s = fmax_libm(m->v_peak_m_s, t0->Vair);
    for (int i = 0; i < 2; i++) {
        mx->tef = fmax_libm(mx->tef, fabs(ax->defl[i]));
        mx->lef = fmax_libm(mx->lef, fabs(ax->defl[2 + i]));
    }
    if (ax->sat && !last)
        m->saturated_s += dt;
    while (ws->idx + 1 < m->n_windows && t >= m->win[ws->idx + 1].t0_s - 1e-9 * dt) {
        window_close(sc, m, ws, dt);
        ws->idx++;
        ws->last_out = -INFINITY;
        ws->nsamp = 0;
    }
    if (ws->idx >= 0) {
        saw_sim_window *w = &m->win[ws->idx];
        if (edeg > sc->req_band * fabs(w->jump_deg_s))
            ws->last_out = t;
        ws->last_t = t;
        ws->nsamp++;
        w->v_min_m_s = fmin_libm(w->v_min_m_s, t0->Vair);
        w->v_max_m_s = fmax_libm(w->v_max_m_s, t0->Vair);
        if (!isnan(s->v_rev))
            w->rev_margin = fmin_libm(w->rev_margin, fabs(t0->Vs - s->v_rev) / s->v_rev);
        if (t >= w->t0_s + sc->req_settle_s) {
            w->max_err_after_deg_s = fmax_libm(w->max_err_after_deg_s, edeg);
            m->max_err_settled_deg_s = fmax_libm(m->max_err_settled_deg_s, edeg);
        }
    }
}

/* One trace row at t (dropped, and counted, when the buffer is full). */
static inline void record_row(saw_sim_trace *trace, double t, const tinput *t0, const double *x,
                              const aux *ax, const hold *h)
{
    if (trace->n_rows >= trace->max_rows) {
        trace->dropped++;
        return;
    }
    double *r = trace->rows + trace->n_rows * SAW_SIM_NCOL;
    r[SAW_SIM_C_T] = t;
    r[SAW_SIM_C_V] = t0->Vair;
    r[SAW_SIM_C_Q] = t0->q;
    r[SAW_SIM_C_ALPHA] = t0->alpha / DEG;
    r[SAW_SIM_C_PREF] = t0->p_ref / DEG;
    r[SAW_SIM_C_P] = x[X_P] / DEG;
    r[SAW_SIM_C_PHI] = x[X_PHI] / DEG;
    for (int i = 0; i < 4; i++) {
        r[SAW_SIM_C_CMD_TEF_L + 2 * i] = ax->cmd[i] / DEG;
        r[SAW_SIM_C_TEF_L + 2 * i] = ax->defl[i] / DEG;
    }
    r[SAW_SIM_C_LROLL] = ax->L_Nm;
    r[SAW_SIM_C_UG] = h->ug;
    r[SAW_SIM_C_WG] = h->wg;
    r[SAW_SIM_C_PG] = h->pg / DEG;
    r[SAW_SIM_C_REV] = t0->bte_c < 0;
    r[SAW_SIM_C_BTE] = h->bte;
    r[SAW_SIM_C_BLE] = h->ble;
    trace->n_rows++;
}

/* RK4 step t_n -> t_n + dt from x with k1 = f(t_n, x); th, t1: the mid and end inputs. Without
 * the lateral terms beta and r stay 0 (their derivatives are 0) and are not combined. */
static inline __attribute__((always_inline)) int rk4_step(saw_sim *s, const hold *h,
                                                          const tinput *th, const tinput *t1,
                                                          double dt, double *x, const double *k1,
                                                          saw_error *err, const int per_step)
{
    const saw_scenario *sc = s->sc;
    const int lat = sc->lat_enabled;
    double xt[NX], k2[NX], k3[NX], k4[NX];
    aux axs;
    int rc;
    _Static_assert(X_BETA == NX - 2 && X_R == NX - 1, "the lateral states last");
    xt[X_BETA] = xt[X_R] = 0;
#pragma GCC unroll 10
    for (int i = 0; i < NX; i++)
        if (i < X_BETA || lat)
            xt[i] = x[i] + 0.5 * dt * k1[i];
    if ((rc = deriv(s, h, th, xt, k2, &axs, err, per_step)))
        return rc;
#pragma GCC unroll 10
    for (int i = 0; i < NX; i++)
        if (i < X_BETA || lat)
            xt[i] = x[i] + 0.5 * dt * k2[i];
    if ((rc = deriv(s, h, th, xt, k3, &axs, err, per_step)))
        return rc;
#pragma GCC unroll 10
    for (int i = 0; i < NX; i++)
        if (i < X_BETA || lat)
            xt[i] = x[i] + dt * k3[i];
    if ((rc = deriv(s, h, t1, xt, k4, &axs, err, per_step)))
        return rc;
#pragma GCC unroll 10
    for (int i = 0; i < NX; i++)
        if (i < X_BETA || lat)
            x[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    /* position limits are hard stops: RK4 must not carry a surface past them */
    x[X_TEL] = clampd(x[X_TEL], sc->te_min_rad, sc->te_max_rad);
    x[X_TER] = clampd(x[X_TER], sc->te_min_rad, sc->te_max_rad);
    x[X_LEL] = clampd(x[X_LEL], sc->le_min_rad, sc->le_max_rad);
    x[X_LER] = clampd(x[X_LER], sc->le_min_rad, sc->le_max_rad);
    return SAW_OK;
}

/* After the last step: close the windows, the RMS, the flutter margin (an error under
 * [envelope] mode = strict) and the lookup counts. Returns rc or the envelope's error. */
static int finish_metrics(saw_sim *s, saw_sim_metrics *m, wstate *ws, double dt, double sum_e2,
                          int rc, saw_error *err)
{
    const saw_scenario *sc = s->sc;
    window_close(sc, m, ws, dt);
    if (m->diverged) /* windows never reached stay unsettled */
        for (int i = ws->idx + 1; i < m->n_windows; i++) {
            m->win[i].settle_s = INFINITY;
            m->settle_worst_s = INFINITY;
        }
    long ns = m->steps + 1;
    m->rms_err_deg_s = sqrt(sum_e2 / (double)ns);
    m->v_flutter_m_s = s->v_flutter;
    m->v_over_vf = isinf(s->v_flutter) ? 0.0 : m->v_peak_m_s / s->v_flutter;
    m->envelope_exceeded = m->v_over_vf * sc->env_margin > 1.0;
    if (rc == SAW_OK && sc->env_strict && m->envelope_exceeded)
        rc = saw_error_set(err, SAW_E_DOMAIN,
                           "%s: airspeed %.2f m/s (gusts included) exceeds V_F / margin = %.2f / "
                           "%.3g = %.2f m/s ([envelope] mode = strict)",
                           sc->path, m->v_peak_m_s, s->v_flutter, sc->env_margin,
                           s->v_flutter / sc->env_margin);
    if (s->aero.counts)
        m->lookups = s->aero.counts(s->aero.ctx, m->clamped, &m->bad_cells);
    return rc;
}

/* The steps of saw_sim_run (per_step: s->per_step, a constant in each instance). Returns
 * the status; the state the metrics need is left in *h, *ws, *sum_e2. */
static inline __attribute__((always_inline)) int run_steps(saw_sim *s, hold *h,
                                                           saw_sim_trace *trace, saw_sim_metrics *m,
                                                           wstate *ws, double *sum_e2,
                                                           saw_error *err, const int per_step)
{
    const saw_scenario *sc = s->sc;
    const int alloc = s->strategy == SAW_STRAT_ALLOCATE;
    double x[NX] = {0}, k1[NX];
    const double dt = sc->dt_s;
    const long N = (long)llround(sc->duration_s / dt);
    tinput t0, th, t1;
    aux ax;
    rad_max mx = {0, 0, 0};
    int rc = SAW_OK;
    saw_scenario_cursor cur;
    saw_scenario_cursor_init(sc, &cur);
    if (alloc)
        allocate_setup(sc, h);
    for (long n = 0; n <= N; n++) {
        double t = n * dt;
        if (n == 0)
            time_base(s, &cur, t, &t0);
        else
            t0 = t1; /* the previous step's end (t1.t is t); its gust part is redone below */
        double gust[3] = {0, 0, 0};
        if (s->has_turb && n < N)
            saw_turb_step(&s->turb, t0.Vs, gust); /* t0.Vs: saw_scenario_speed(sc, t) */
        else if (s->has_turb)
            saw_turb_sample(&s->turb, gust);
        h->ug = gust[SAW_TURB_U];
        h->wg = gust[SAW_TURB_W];
        h->pg = gust[SAW_TURB_P];
        if (n == 0 || s->has_turb) /* without gusts t1's gust part holds at t0 unchanged */
            time_gust(s, h, &t0);
        if (per_step && (rc = base_eval(s, h, &t0, x, err)))
            break;
        if ((rc = deriv(s, h, &t0, x, k1, &ax, err, per_step)))
            break;

        /* ---- sample at t_n: metrics and trace ---- */
        sample_metrics(s, m, ws, &mx, &t0, x, &ax, t, n == N, dt, sum_e2);
        if (trace && n % sc->record_every == 0)
            record_row(trace, t, &t0, x, &ax, h);
        m->t_end_s = t;
        if (!isfinite(x[X_P]) || fabs(x[X_P]) > 10.0) {
            m->diverged = 1;
            break;
        }
        if (n == N)
            break;
        if (s->stop && (n & 1023) == 0 && *s->stop) {
            rc = saw_error_set(err, SAW_E_INTR, "interrupted at t = %.3f s", t);
            break;
        }

        /* ---- RK4 step t_n -> t_n + dt ---- */
        time_base(s, &cur, t + 0.5 * dt, &th);
        time_gust(s, h, &th);
        time_base(s, &cur, (n + 1) * dt, &t1);
        time_gust(s, h, &t1);
        if ((rc = rk4_step(s, h, &th, &t1, dt, x, k1, err, per_step)))
            break;
        /* effectiveness for the next step: the tables at this step's start state */
        h->bte = ax.bte_w;
        h->ble = ax.ble_w;
        if (alloc)
            allocate_setup(sc, h);
        m->steps++;
    }
    m->max_p_deg_s = mx.p / DEG;
    m->max_tef_deg = mx.tef / DEG;
    m->max_lef_deg = mx.lef / DEG;
    return rc;
}

int saw_sim_run(saw_sim *s, uint64_t seed, uint64_t run, const saw_sim_dispersion *disp,
                saw_sim_trace *trace, saw_sim_metrics *m, saw_error *err)
{
    const saw_scenario *sc = s->sc;
    saw_sim_dispersion nominal;
    if (!disp) {
        saw_sim_dispersion_nominal(&nominal);
        disp = &nominal;
    }
    memset(m, 0, sizeof *m);
    m->v_rev_m_s = s->v_rev;
    m->settle_worst_s = 0;
    if (trace)
        trace->n_rows = trace->dropped = 0;
    if (s->aero.reset_counts)
        s->aero.reset_counts(s->aero.ctx);
    setup_windows(sc, m);

    int rc = SAW_OK;
    if (s->has_turb && (rc = start_turbulence(s, seed, run, err)))
        return rc;
    hold h;
    init_hold(s, disp, &h);
    double sum_e2 = 0;
    wstate ws = {-1, -INFINITY, 0, 0};
    if (s->per_step)
        rc = run_steps(s, &h, trace, m, &ws, &sum_e2, err, 1);
    else
        rc = run_steps(s, &h, trace, m, &ws, &sum_e2, err, 0);
    return finish_metrics(s, m, &ws, sc->dt_s, sum_e2, rc, err);
}

/* ---- batches: several runs in lockstep --------------------------------------------------
 *
 * saw_sim_run_batch steps up to SAW_SIM_BATCH_MAX runs together. One run's step is a chain
 * of dependent operations (docs/performance.md); runs are independent, so their chains can
 * overlap. The state that the derivative reads and writes is held as vectors over the runs
 * ("lanes", lane k = run k of the batch), and every vector operation below is the scalar
 * path's operation, in its order, on each lane: +, -, *, / and comparisons are exactly
 * rounded element by element, no multiply-add is contracted (the vector variants are
 * compiled with fp-contract=off, the scalar path in ISO C mode has none), and branches
 * become selections of the value the branch would have computed. So lane k carries the
 * bits of saw_sim_run on run k. What is not vectorised -- the table lookups, the random
 * draws, the metrics and the trace -- is the scalar path's own code, called per lane; what
 * depends on time alone (speed schedule, trim curve, reference) is computed once per step
 * for all lanes. Lanes of runs that ended (diverged, failed) or that the batch does not fill
 * are parked: their values are computed and ignored. */

#define LANES SAW_SIM_BATCH_MAX

/* The lanes' values: one row of LANES doubles per quantity, lane k in element k (64-byte
 * rows, so that a row is one AVX-512 vector, two AVX2 or four SSE2 ones). */
typedef double lanes_d[LANES];

/* hold, per lane. The per-step linearisation keeps per wing what wing_moments reads. */
typedef struct vhold {
    lanes_d ug, wg, pg, bte, ble, inv_tau, inv_ixx, ctrl_scale, damp_scale;
    long lag[LANES]; /* -1: a lagged actuator (tau > 0), 0: ideal */
    lanes_d bM[2], bdtef[2], bdlef[2], bdp[2], bdalpha[2];
    lanes_d btef[2], blef[2], bpw[2], balpha;
    /* allocate: the parts of allocate2 that depend on bte, ble alone (allocate_setup) */
    lanes_d a_B0w, a_B1w, a_S, a_S0, a_S1;
} vhold;
_Static_assert(sizeof(long) == sizeof(double), "a lane mask is as wide as a double");

/* The gust part of tinput, per lane (the time part is shared: a scalar tinput). */
typedef struct vtin {
    lanes_d Vair, alpha, q, sched;
} vtin;

typedef struct vaux {
    lanes_d cmd[4], defl[4], L_Nm, bte_w, ble_w;
    lanes_d sat; /* 1: a surface at its position limit, else 0 */
} vaux;

/* The wing moments a derivative uses, per wing and lane. */
typedef struct vwing {
    lanes_d M[2], dtef[2], dlef[2], dp[2];
} vwing;

/* The metrics that sample_metrics accumulates at every sample, per lane (the window
 * bookkeeping that depends on time alone is shared: struct batch). Written into each
 * lane's saw_sim_metrics and wstate by lane_flush. */
typedef struct vmet {
    lanes_d sum_e2, max_err, max_p, v_peak, max_tef, max_lef, sat_s, max_err_settled;
    lanes_d last_out;                    /* [s] wstate.last_out */
    lanes_d w_vmin, w_vmax, w_err_after; /* the current window's v_min, v_max, max_err_after */
} vmet;

/* The batch: the sims (one per lane), the per-lane outputs and the scalar state that the
 * per-lane code (metrics, trace) uses. */
typedef struct batch {
    lanes_d x[NX] __attribute__((aligned(64))); /* the state */
    vhold vh;
    vmet vm;
    /* the window bookkeeping of sample_metrics, the same in every lane */
    int widx, nsamp;           /* wstate.idx, wstate.nsamp */
    double last_t, rev_margin; /* wstate.last_t, the current window's rev_margin */
    double t_sampled;          /* [s] time of the last sample (saw_sim_metrics.t_end_s) */
    int n;                     /* lanes in use */
    unsigned live;             /* bit k: lane k's run goes on */
    saw_sim *sim[LANES];       /* lane k's sim (its provider, turbulence, counters) */
    saw_sim_trace *tr[LANES];
    saw_sim_metrics *m[LANES];
    saw_error *err[LANES];
    int *rc;
    hold h[LANES]; /* the scalar holds of init_hold (uniform fields are read here) */
    wstate ws[LANES];
    double sum_e2[LANES];
} batch;

/* The provider on both wings of sim s, left then right (a failure ends the pair): the
 * table's two queries in one call. */
static int wings_eval(saw_sim *s, const saw_sim_wing_in in[2], saw_sim_wing_out o[2],
                      saw_error *err)
{
    if (s->aero.eval == table_eval && s->aero.ctx == &s->tab)
        return table_eval2(s, in, o, err);
    for (int w = 0; w < 2; w++) {
        int rc = s->aero.eval(s->aero.ctx, w, &in[w], &o[w], err);
        if (rc)
            return rc;
    }
    return SAW_OK;
}

/* The wing moments from the provider, per lane (aero at every stage): returns the lanes
 * whose provider failed (their err and rc set). */
static unsigned veval_wings(batch *b, unsigned lanes, const vtin *tv, const vaux *ax,
                            const lanes_d pr, vwing *o)
{
    unsigned failed = 0;
    for (int k = 0; k < b->n; k++) {
        if (!(lanes >> k & 1))
            continue;
        saw_sim *s = b->sim[k];
        saw_sim_wing_in in[2] = {
            {ax->defl[0][k], ax->defl[2][k], tv->alpha[k], tv->Vair[k], -pr[k]},
            {ax->defl[1][k], ax->defl[3][k], tv->alpha[k], tv->Vair[k], pr[k]},
        };
        saw_sim_wing_out out[2];
        int rc = wings_eval(s, in, out, b->err[k]);
        if (rc) {
            b->rc[k] = rc;
            failed |= 1u << k;
            continue;
        }
        for (int w = 0; w < 2; w++) {
            o->M[w][k] = out[w].M_Nm;
            o->dtef[w][k] = out[w].dM_dtef;
            o->dlef[w][k] = out[w].dM_dlef;
            o->dp[w][k] = out[w].dM_dp;
        }
    }
    return failed;
}

/* base_eval's provider calls on the live lanes, at the surfaces defl: the step's
 * linearisation. Returns the lanes whose provider failed. */
static unsigned vbase_calls(batch *b, const vtin *tv, const lanes_d defl[4], const lanes_d pr)
{
    vhold *h = &b->vh;
    unsigned failed = 0;
    for (int k = 0; k < b->n; k++) {
        if (!(b->live >> k & 1))
            continue;
        saw_sim *s = b->sim[k];
        saw_sim_wing_in in[2] = {
            {defl[0][k], defl[2][k], tv->alpha[k], tv->Vair[k], -pr[k]},
            {defl[1][k], defl[3][k], tv->alpha[k], tv->Vair[k], pr[k]},
        };
        saw_sim_wing_out o[2];
        int rc = wings_eval(s, in, o, b->err[k]);
        if (rc) {
            b->rc[k] = rc;
            failed |= 1u << k;
            continue;
        }
        for (int w = 0; w < 2; w++) {
            h->bM[w][k] = o[w].M_Nm;
            h->bdtef[w][k] = o[w].dM_dtef;
            h->bdlef[w][k] = o[w].dM_dlef;
            h->bdp[w][k] = o[w].dM_dp;
            h->bdalpha[w][k] = o[w].dM_dalpha;
            h->btef[w][k] = in[w].tef_rad;
            h->blef[w][k] = in[w].lef_rad;
            h->bpw[w][k] = in[w].p_w_rad_s;
        }
        h->balpha[k] = in[0].alpha_rad;
    }
    return failed;
}

/* base_eval's table queries on the live lanes at the coordinates xq (table_point's, per
 * lane: tef left and right, lef left and right, alpha [deg]; speed tv->Vair): the outputs
 * the linearisation takes into the rows of b->vh (bM: the moment without the roll-rate
 * term, which the vector code adds). Returns the lanes whose query failed. */
static unsigned vbase_table(batch *b, const vtin *tv, const lanes_d xq[5])
{
    vhold *h = &b->vh;
    unsigned failed = 0;
    for (int k = 0; k < b->n; k++) {
        if (!(b->live >> k & 1))
            continue;
        const double x[2][SAW_TABLE_NAXES] = {{xq[0][k], xq[2][k], xq[4][k], tv->Vair[k]},
                                              {xq[1][k], xq[3][k], xq[4][k], tv->Vair[k]}};
        double y[2][SAW_TABLE_NOUT];
        int rc[2];
        int st = table_pair(b->sim[k], x, y, rc, b->err[k]);
        if (st) {
            b->rc[k] = st;
            failed |= 1u << k;
            continue;
        }
        for (int w = 0; w < 2; w++) {
            h->bM[w][k] = y[w][SAW_T_M];
            h->bdtef[w][k] = y[w][SAW_T_DM_DTEF];
            h->bdlef[w][k] = y[w][SAW_T_DM_DLEF];
            h->bdp[w][k] = y[w][SAW_T_DM_DP];
            h->bdalpha[w][k] = y[w][SAW_T_DM_DALPHA];
        }
    }
    return failed;
}

/* The lane's scalar view of a sample: tinput, state and aux as the scalar path has them. */
static void lane_view(const batch *b, int k, const tinput *ti, const vtin *tv, const vaux *ax,
                      tinput *t, double *x, aux *a, hold *h)
{
    *t = *ti;
    t->Vair = tv->Vair[k];
    t->alpha = tv->alpha[k];
    t->q = tv->q[k];
    t->sched = tv->sched[k];
    for (int i = 0; i < NX; i++)
        x[i] = b->x[i][k];
    for (int i = 0; i < 4; i++) {
        a->cmd[i] = ax->cmd[i][k];
        a->defl[i] = ax->defl[i][k];
    }
    a->L_Nm = ax->L_Nm[k];
    a->bte_w = ax->bte_w[k];
    a->ble_w = ax->ble_w[k];
    a->sat = ax->sat[k] != 0;
    *h = b->h[k];
    h->ug = b->vh.ug[k];
    h->wg = b->vh.wg[k];
    h->pg = b->vh.pg[k];
    h->bte = b->vh.bte[k];
    h->ble = b->vh.ble[k];
}

/* Lane k's accumulated metrics and window state into its saw_sim_metrics and wstate, as
 * saw_sim_run would have them now. */
static void lane_flush(batch *b, int k)
{
    saw_sim_metrics *m = b->m[k];
    const vmet *v = &b->vm;
    m->max_err_deg_s = v->max_err[k];
    m->max_p_deg_s = v->max_p[k];
    m->v_peak_m_s = v->v_peak[k];
    m->max_tef_deg = v->max_tef[k];
    m->max_lef_deg = v->max_lef[k];
    m->saturated_s = v->sat_s[k];
    m->max_err_settled_deg_s = v->max_err_settled[k];
    m->t_end_s = b->t_sampled;
    b->sum_e2[k] = v->sum_e2[k];
    b->ws[k] = (wstate){b->widx, v->last_out[k], b->last_t, b->nsamp};
    if (b->widx >= 0) {
        saw_sim_window *w = &m->win[b->widx];
        w->v_min_m_s = v->w_vmin[k];
        w->v_max_m_s = v->w_vmax[k];
        w->max_err_after_deg_s = v->w_err_after[k];
        w->rev_margin = b->rev_margin;
    }
}

/* The window bookkeeping of sample_metrics at t (shared by the lanes): close the windows
 * that end and open the next, as sample_metrics does in each run. Returns 1 if a window is
 * open. */
static int lanes_windows(batch *b, double t, double dt)
{
    const saw_sim_metrics *m0 = NULL;
    for (int k = 0; k < b->n && !m0; k++)
        if (b->live >> k & 1)
            m0 = b->m[k];
    if (!m0)
        return 0;
    const saw_scenario *sc = b->sim[0]->sc;
    while (b->widx + 1 < m0->n_windows && t >= m0->win[b->widx + 1].t0_s - 1e-9 * dt) {
        for (int k = 0; k < b->n; k++)
            if (b->live >> k & 1) {
                lane_flush(b, k);
                window_close(sc, b->m[k], &b->ws[k], dt);
            }
        b->widx++;
        b->nsamp = 0;
        const saw_sim_window *w = &m0->win[b->widx];
        for (int k = 0; k < LANES; k++) {
            b->vm.last_out[k] = -INFINITY;
            b->vm.w_vmin[k] = w->v_min_m_s;
            b->vm.w_vmax[k] = w->v_max_m_s;
            b->vm.w_err_after[k] = w->max_err_after_deg_s;
        }
        b->rev_margin = w->rev_margin;
    }
    return b->widx >= 0;
}

/* The end of lane k's run (status rc): its metrics are closed and it is parked. */
static void lane_end(batch *b, int k, int rc)
{
    saw_sim *s = b->sim[k];
    lane_flush(b, k);
    b->rc[k] = finish_metrics(s, b->m[k], &b->ws[k], s->sc->dt_s, b->sum_e2[k], rc, b->err[k]);
    b->live &= ~(1u << k);
    /* parked at rest: a diverged state would otherwise run on into inf and NaN */
    for (int i = 0; i < NX; i++)
        b->x[i][k] = 0.0;
    for (int w = 0; w < 2; w++)
        b->vh.bM[w][k] = b->vh.bdtef[w][k] = b->vh.bdlef[w][k] = b->vh.bdp[w][k] =
            b->vh.bdalpha[w][k] = 0.0;
}

/* Lanes that ended in a failure (rc already set by the provider). */
static void lanes_failed(batch *b, unsigned failed)
{
    for (int k = 0; k < b->n; k++)
        if (failed >> k & 1)
            lane_end(b, k, b->rc[k]);
}

/* The start of each run as saw_sim_run makes it; a lane whose turbulence cannot start ends
 * there (as saw_sim_run returns before its loop). Lanes without a run get a nominal hold. */
static void lanes_start(batch *b, uint64_t seed, const uint64_t run[],
                        const saw_sim_dispersion disp[])
{
    saw_sim_dispersion nominal;
    saw_sim_dispersion_nominal(&nominal);
    b->live = 0;
    for (int k = 0; k < LANES; k++) {
        if (k >= b->n) {
            init_hold(b->sim[0], &nominal, &b->h[k]);
            continue;
        }
        saw_sim *s = b->sim[k];
        saw_sim_metrics *m = b->m[k];
        memset(m, 0, sizeof *m);
        m->v_rev_m_s = s->v_rev;
        m->settle_worst_s = 0;
        if (b->tr[k])
            b->tr[k]->n_rows = b->tr[k]->dropped = 0;
        if (s->aero.reset_counts)
            s->aero.reset_counts(s->aero.ctx);
        setup_windows(s->sc, m);
        b->rc[k] = SAW_OK;
        if (s->has_turb && (b->rc[k] = start_turbulence(s, seed, run[k], b->err[k]))) {
            init_hold(b->sim[0], &nominal, &b->h[k]);
            continue;
        }
        init_hold(s, disp ? &disp[k] : &nominal, &b->h[k]);
        b->live |= 1u << k;
    }
    /* sample_metrics' start: the metrics zero (memset), wstate {-1, -inf, 0, 0} */
    memset(&b->vm, 0, sizeof b->vm);
    for (int k = 0; k < LANES; k++)
        b->vm.last_out[k] = -INFINITY;
    b->widx = -1;
    b->nsamp = 0;
    b->last_t = 0;
    b->rev_margin = INFINITY;
    b->t_sampled = 0;
    vhold *vh = &b->vh;
    memset(vh, 0, sizeof *vh);
    for (int k = 0; k < LANES; k++) {
        const hold *h = &b->h[k];
        vh->bte[k] = h->bte;
        vh->ble[k] = h->ble;
        vh->inv_tau[k] = h->inv_tau;
        vh->inv_ixx[k] = h->inv_ixx;
        vh->ctrl_scale[k] = h->ctrl_scale;
        vh->damp_scale[k] = h->damp_scale;
        vh->lag[k] = h->tau > 0 ? -1 : 0;
    }
    memset(b->x, 0, sizeof b->x);
}

/* The gusts of the live lanes at step n (held over the step); Vs: the speed at its start. */
static void lanes_gusts(batch *b, long n, long N, double Vs)
{
    saw_turb *tu[LANES] = {0}; /* all set below as far as cnt (gcc cannot see it) */
    double g[LANES][SAW_TURB_NCH];
    int idx[LANES], cnt = 0;
    for (int k = 0; k < b->n; k++)
        if (b->live >> k & 1) {
            idx[cnt] = k;
            tu[cnt++] = &b->sim[k]->turb;
        }
    if (n < N) {
        saw_turb_step_many(tu, cnt, Vs, g);
    } else {
        for (int j = 0; j < cnt; j++)
            saw_turb_sample(tu[j], g[j]);
    }
    for (int j = 0; j < cnt; j++) {
        b->vh.ug[idx[j]] = g[j][SAW_TURB_U];
        b->vh.wg[idx[j]] = g[j][SAW_TURB_W];
        b->vh.pg[idx[j]] = g[j][SAW_TURB_P];
    }
}

/* The per-lane part of the sample at t_n (after the vector metrics): the trace rows, and
 * the end of the lanes whose roll rate diverged (mask bit k). */
static void lanes_sample_end(batch *b, long n, double t, const tinput *ti, const vtin *tv,
                             const vaux *ax, unsigned diverged)
{
    const saw_scenario *sc = b->sim[0]->sc;
    b->t_sampled = t;
    for (int k = 0; k < b->n; k++) {
        if (!(b->live >> k & 1))
            continue;
        if (b->tr[k] && n % sc->record_every == 0) {
            tinput t0;
            double x[NX];
            aux a;
            hold h;
            lane_view(b, k, ti, tv, ax, &t0, x, &a, &h);
            record_row(b->tr[k], t, &t0, x, &a, &h);
        }
        if (diverged >> k & 1) {
            b->m[k]->diverged = 1;
            lane_end(b, k, SAW_OK);
        }
    }
}

/* One instance of the lockstep code per instruction set (runtime/sim_lanes.h), each on its
 * own vector width: 8 doubles (a row of lanes) in one AVX-512 register, 4 in AVX2, 2 in
 * SSE2. Each is compiled with its target throughout: a helper without the target's vector
 * instructions, inlined into an instance, would have its lane masks lowered element by
 * element first. fp-contract=off: a multiply-add fused in one instance and not in another
 * would change the last bit of the runs. */
#define LANE_CAT2(name, isa) name##_##isa
#define LANE_CAT(name, isa)  LANE_CAT2(name, isa)
#define LANE(name)           LANE_CAT(name, SAW_LANE_ISA)

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SAW_SIM_X86 1
#include <immintrin.h>
#endif

#define SAW_LANE_ISA generic
#define SAW_LANE_W   2
#ifdef SAW_SIM_X86
#define SAW_LANE_MAX(a, b) _mm_max_pd((__m128d)(a), (__m128d)(b))
#define SAW_LANE_MIN(a, b) _mm_min_pd((__m128d)(a), (__m128d)(b))
#endif
#include "sim_lanes.h"
#undef SAW_LANE_ISA
#undef SAW_LANE_W
#undef SAW_LANE_MAX
#undef SAW_LANE_MIN

#ifdef SAW_SIM_X86
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#pragma GCC target("avx2")
/* (the clamps as blends: as max and min they measured 7 % slower here) */
#define SAW_LANE_ISA    avx2
#define SAW_LANE_W      4
#define SAW_LANE_BLENDV 1
#include "sim_lanes.h"
#undef SAW_LANE_ISA
#undef SAW_LANE_W
#undef SAW_LANE_BLENDV
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#pragma GCC target("avx512f,avx512dq")
#define SAW_LANE_ISA       avx512
#define SAW_LANE_W         8
#define SAW_LANE_MAX(a, b) _mm512_max_pd((__m512d)(a), (__m512d)(b))
#define SAW_LANE_MIN(a, b) _mm512_min_pd((__m512d)(a), (__m512d)(b))
#include "sim_lanes.h"
#undef SAW_LANE_ISA
#undef SAW_LANE_W
#undef SAW_LANE_MAX
#undef SAW_LANE_MIN
#pragma GCC pop_options
#endif

static void run_lockstep_any(batch *b, uint64_t seed, const uint64_t run[],
                             const saw_sim_dispersion disp[])
{
    switch (b->sim[0]->lanes_isa) {
#ifdef SAW_SIM_X86
    case LANES_AVX512:
        run_lockstep_avx512(b, seed, run, disp);
        break;
    case LANES_AVX2:
        run_lockstep_avx2(b, seed, run, disp);
        break;
#endif
    default:
        run_lockstep_generic(b, seed, run, disp);
        break;
    }
}

/* Sims that can share their steps: the same scenario, options and trim curve (made by
 * saw_sim_create from the same scenario and options), each with its own provider. */
static int lockstep_ok(saw_sim *const sims[], int n)
{
    const saw_sim *a = sims[0];
    if (a->mode != SAW_AEROMODE_TABLE && a->mode != SAW_AEROMODE_LINEAR)
        return 0;
    for (int k = 1; k < n; k++) {
        const saw_sim *s = sims[k];
        if (s == a || s->sc != a->sc || s->stop != a->stop || s->strategy != a->strategy ||
            s->mode != a->mode || s->per_step != a->per_step || s->has_turb != a->has_turb ||
            s->n_curve != a->n_curve || s->v0 != a->v0 || s->dv != a->dv ||
            s->rho_kg_m3 != a->rho_kg_m3 || s->q_ref_Pa != a->q_ref_Pa || s->A_te != a->A_te ||
            s->A_le != a->A_le || s->bte_ref != a->bte_ref || s->ble_ref != a->ble_ref ||
            s->g_m_s2 != a->g_m_s2 || s->Ixx_kgm2 != a->Ixx_kgm2 ||
            memcmp(&s->tp, &a->tp, sizeof s->tp) != 0 ||
            memcmp(s->alpha_c, a->alpha_c, 3 * (size_t)a->n_curve * sizeof(double)) != 0)
            return 0;
        for (int j = 0; j < k; j++)
            if (sims[j] == s)
                return 0;
    }
    return 1;
}

void saw_sim_run_batch(saw_sim *const sims[], int n, uint64_t seed, const uint64_t run[],
                       const saw_sim_dispersion disp[], saw_sim_trace *const trace[],
                       saw_sim_metrics m[], saw_error err[], int rc[])
{
    assert(n >= 1 && n <= SAW_SIM_BATCH_MAX);
    if (n == 1 || !lockstep_ok(sims, n)) {
        for (int k = 0; k < n; k++)
            rc[k] = saw_sim_run(sims[k], seed, run[k], disp ? &disp[k] : NULL,
                                trace ? trace[k] : NULL, &m[k], &err[k]);
        return;
    }
    batch local __attribute__((aligned(64))); /* the vectors are 8 doubles wide */
    batch *b = &local;
    b->n = n;
    b->rc = rc;
    for (int k = 0; k < LANES; k++) {
        b->sim[k] = k < n ? sims[k] : NULL;
        b->tr[k] = k < n && trace ? trace[k] : NULL;
        b->m[k] = k < n ? &m[k] : NULL;
        b->err[k] = k < n ? &err[k] : NULL;
    }
    run_lockstep_any(b, seed, run, disp);
}
