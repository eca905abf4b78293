/*
 * sim_lanes.h -- the vector code of saw_sim_run_batch (runtime/sim.c), included by sim.c
 * once per instruction set: SAW_LANE_ISA names the instance (LANE(f) is f_<isa>) and
 * SAW_LANE_W is its vector width in doubles (8 AVX-512, 4 AVX2, 2 SSE2). The derivative,
 * the control law, the gust inputs and the RK4 step of saw_sim_run on each lane, a vector
 * of SAW_LANE_W lanes at a time, and the lockstep loop. Private to sim.c: it uses sim.c's
 * static types and functions; the comment above struct batch there says why every lane
 * gets the scalar path's bits.
 */

#define LV LANE(lv)
#define LM LANE(lm)
typedef double LV __attribute__((vector_size(SAW_LANE_W * sizeof(double))));
typedef long LM __attribute__((vector_size(SAW_LANE_W * sizeof(double))));

static inline __attribute__((always_inline)) LV LANE(ld)(const double *p)
{
    LV v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline __attribute__((always_inline)) void LANE(st)(double *p, LV v)
{
    memcpy(p, &v, sizeof v);
}

static inline __attribute__((always_inline)) LM LANE(ldm)(const long *p)
{
    LM v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* A broadcast with no arithmetic (0 + -0.0 would be +0.0). */
static inline __attribute__((always_inline)) LV LANE(bc)(double s)
{
    LV v = {0};
    for (int i = 0; i < SAW_LANE_W; i++)
        v[i] = s;
    return v;
}

/* m ? a : b per lane (m: all ones or zero, a comparison's result). AVX2 has a blend on the
 * mask's sign bits (one instruction for the and, and-not and or). */
static inline __attribute__((always_inline)) LV LANE(sel)(LM m, LV a, LV b)
{
#ifdef SAW_LANE_BLENDV
    return (LV)_mm256_blendv_pd((__m256d)b, (__m256d)a, (__m256d)m);
#else
    return (LV)((m & (LM)a) | (~m & (LM)b));
#endif
}

static inline __attribute__((always_inline)) LV LANE(fabs)(LV a)
{
    LM mag = {0};
    for (int i = 0; i < SAW_LANE_W; i++)
        mag[i] = 0x7fffffffffffffffL;
    return (LV)((LM)a & mag);
}

/* clampd per lane: x < lo ? lo : x > hi ? hi : x. The x86 max (min) instruction gives its
 * first operand if it is the larger (smaller), else its second, NaN and equal zeros
 * included: max(lo, x) is x < lo ? lo : x and min(hi, y) is y > hi ? hi : y, bit for bit. */
static inline __attribute__((always_inline)) LV LANE(clamp)(LV x, LV lo, LV hi)
{
#ifdef SAW_LANE_MAX
    return (LV)SAW_LANE_MIN(hi, SAW_LANE_MAX(lo, x));
#else
    return LANE(sel)(x < lo, lo, LANE(sel)(x > hi, hi, x));
#endif
}

/* libm's fmax, fmin per lane: the other operand when one is NaN, else x > y ? x : y
 * (x < y ? x : y) as maxsd (minsd) gives it. */
static inline __attribute__((always_inline)) LV LANE(fmax)(LV x, LV y)
{
    return LANE(sel)(y != y, x, LANE(sel)(x != x, y, LANE(sel)(x > y, x, y)));
}

static inline __attribute__((always_inline)) LV LANE(fmin)(LV x, LV y)
{
    return LANE(sel)(y != y, x, LANE(sel)(x != x, y, LANE(sel)(x < y, x, y)));
}

#define VLD    LANE(ld)
#define VST    LANE(st)
#define VBC    LANE(bc)
#define VSEL   LANE(sel)
#define VABS   LANE(fabs)
#define VCLAMP LANE(clamp)

/* The parts of allocate2 that depend on the effectiveness B = (bte, ble) alone, which is
 * held over a step: computed once per step instead of at every stage. */
static inline __attribute__((always_inline)) void LANE(allocate_setup)(batch *b)
{
    const saw_scenario *sc = b->sim[0]->sc;
    vhold *h = &b->vh;
    const LV w0 = VBC(sc->w_te), w1 = VBC(sc->w_le), zero = VBC(0.0);
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        const LV B0 = VLD(&h->bte[o]), B1 = VLD(&h->ble[o]);
        const LV S0 = zero + B0 * B0 / w0; /* allocate2's S of pass 0, one term at a time */
        VST(&h->a_S0[o], S0);
        VST(&h->a_S1[o], zero + B1 * B1 / w1);
        VST(&h->a_S[o], S0 + B1 * B1 / w1);
        VST(&h->a_B0w[o], B0 / w0);
        VST(&h->a_B1w[o], B1 / w1);
    }
}

/* The demand split of the allocate strategy, allocate2 on each lane. Its two passes end in
 * one of four ways per lane: no effectiveness (S <= 0: nothing deflects), no surface past
 * its limit (the first split), or the worst surface fixed at its limit and the other given
 * the rest (its own limit applied, or its first value if it has no effectiveness). All four
 * are computed and the lane's one selected by the comparisons allocate2 makes. A ratio
 * |d|/A > 1 is tested as |d| > A: for positive A the two agree exactly (|d| > A means
 * |d| >= A (1 + 2^-52), whose quotient rounds above 1). */
static inline __attribute__((always_inline)) void LANE(allocate2)(const batch *b, LV v, int o,
                                                                  LV *d0p, LV *d1p, LV *vach)
{
    const saw_sim *s = b->sim[0];
    const vhold *h = &b->vh;
    const LV B0 = VLD(&h->bte[o]), B1 = VLD(&h->ble[o]);
    const LV B0w = VLD(&h->a_B0w[o]), B1w = VLD(&h->a_B1w[o]);
    const LV S = VLD(&h->a_S[o]), S0 = VLD(&h->a_S0[o]), S1 = VLD(&h->a_S1[o]);
    const LV A0 = VBC(s->A_te), A1 = VBC(s->A_le);
    const LV one = VBC(1.0), zero = VBC(0.0);
    /* pass 0: nothing fixed */
    const LV d0n = B0w * v / S, d1n = B1w * v / S;
    const LV r0 = VABS(d0n) / A0, r1 = VABS(d1n) / A1;
    const LV wr = VSEL(r0 > one, r0, one);
    /* pass 1 with TE fixed at its limit: LE takes the rest */
    const LV c0 = VSEL(d0n > zero, A0, -A0);
    LV df1 = B1w * (v - B0 * c0) / S1;
    df1 = VSEL(VABS(df1) > A1, VSEL(df1 > zero, A1, -A1), df1);
    df1 = VSEL(S1 > zero, df1, d1n);
    /* pass 1 with LE fixed: TE takes the rest */
    const LV c1 = VSEL(d1n > zero, A1, -A1);
    LV df0 = B0w * (v - B1 * c1) / S0;
    df0 = VSEL(VABS(df0) > A0, VSEL(df0 > zero, A0, -A0), df0);
    df0 = VSEL(S0 > zero, df0, d0n);
    /* the worst ratio: LE if r1 > max(r0, 1), else TE if r0 > 1, else none */
    LV d0 = VSEL(r1 > wr, df0, VSEL(r0 > one, c0, d0n));
    LV d1 = VSEL(r1 > wr, c1, VSEL(r0 > one, df1, d1n));
    d0 = VSEL(S > zero, d0, zero);
    d1 = VSEL(S > zero, d1, zero);
    *d0p = VCLAMP(d0, -A0, A0);
    *d1p = VCLAMP(d1, -A1, A1);
    *vach = B0 * *d0p + B1 * *d1p;
}

/* pid_demand, split_demand, integral_rate and actuators on lanes o .. o + SAW_LANE_W - 1. */
static inline __attribute__((always_inline)) void LANE(control)(const batch *b, const tinput *ti,
                                                                const vtin *tv, const lanes_d *x,
                                                                lanes_d *dx, vaux *ax, int o)
{
    const saw_sim *s = b->sim[0];
    const saw_scenario *sc = s->sc;
    const hold *h0 = &b->h[0]; /* the fields that are the same in every lane */
    const vhold *h = &b->vh;
    const LV zero = VBC(0.0), one = VBC(1.0);
    const LV p = VLD(&x[X_P][o]);
    const LV e = VBC(ti->p_ref) - p;
    /* pid_demand */
    const LV y = sc->deriv_on == SAW_DERIV_ERROR ? e : p;
    const LV ydot = (y - VLD(&x[X_F][o])) * h0->inv_tau_d;
    const LV D = sc->deriv_on == SAW_DERIV_ERROR ? sc->kd * ydot : -sc->kd * ydot;
    const LV v = sc->kp_per_s * e + VLD(&x[X_I][o]) + D;
    /* split_demand */
    LV dte = zero, dle = zero, vach = zero;
    const LV Ate = VBC(s->A_te), Ale = VBC(s->A_le);
    switch (s->strategy) {
    case SAW_STRAT_TE: {
        LV B = s->bte_ref * VLD(&tv->sched[o]);
        dte = VCLAMP(v / B, -Ate, Ate);
        vach = B * dte;
        break;
    }
    case SAW_STRAT_LE: {
        LV B = s->ble_ref * VLD(&tv->sched[o]);
        dle = VCLAMP(v / B, -Ale, Ale);
        vach = B * dle;
        break;
    }
    case SAW_STRAT_TE_REVERSAL: { /* B depends on time alone */
        double mag = fmax(fabs(ti->bte_c), sc->eff_floor * fabs(s->bte_ref));
        double B = ti->bte_c >= 0 ? mag : -mag;
        dte = VCLAMP(v / B, -Ate, Ate);
        vach = B * dte;
        break;
    }
    default:
        LANE(allocate2)(b, v, o, &dte, &dle, &vach);
        break;
    }
    VST(&ax->sat[o], VSEL(VABS(dte) >= VBC(s->A_te * (1 - 1e-12)), one,
                          VSEL(VABS(dle) >= VBC(s->A_le * (1 - 1e-12)), one, zero)));
    /* integral_rate */
    LV Idot = sc->ki_per_s2 * e;
    if (sc->ki_per_s2 == 0)
        Idot = zero;
    else if (sc->antiwindup == SAW_AW_BACKCALC)
        Idot += (vach - v) * h0->inv_tt;
    else if (sc->antiwindup == SAW_AW_CLAMP)
        Idot = VSEL(vach != v, VSEL(Idot * v > zero, zero, Idot), Idot);
    VST(&dx[X_I][o], Idot);
    VST(&dx[X_F][o], ydot);
    /* actuators */
    const LV temin = VBC(sc->te_min_rad), temax = VBC(sc->te_max_rad);
    const LV lemin = VBC(sc->le_min_rad), lemax = VBC(sc->le_max_rad);
    const LV rate = VBC(sc->act_rate_rad_s);
    const LV cmd[4] = {VCLAMP(dte, temin, temax), VCLAMP(-dte, temin, temax),
                       VCLAMP(dle, lemin, lemax), VCLAMP(-dle, lemin, lemax)};
    const LM lag = LANE(ldm)(&h->lag[o]);
    const LV inv_tau = VLD(&h->inv_tau[o]);
    for (int i = 0; i < 4; i++) {
        const LV xi = VLD(&x[X_TEL + i][o]);
        VST(&ax->cmd[i][o], cmd[i]);
        VST(&ax->defl[i][o], VSEL(lag, xi, cmd[i]));
        VST(&dx[X_TEL + i][o], VSEL(lag, VCLAMP((cmd[i] - xi) * inv_tau, -rate, rate), zero));
    }
}

/* wing_moments (from the step's linearisation when per_step, else from the provider's
 * outputs wo) and the roll and lateral dynamics of deriv on lanes o .. o + SAW_LANE_W - 1. */
static inline __attribute__((always_inline)) void LANE(dynamics)(const batch *b, int per_step,
                                                                 const vtin *tv, const vwing *wo,
                                                                 const lanes_d *x, lanes_d *dx,
                                                                 vaux *ax, int o)
{
    const saw_sim *s = b->sim[0];
    const saw_scenario *sc = s->sc;
    const hold *h0 = &b->h[0];
    const vhold *h = &b->vh;
    const LV p = VLD(&x[X_P][o]);
    const LV pr = p - VLD(&h->pg[o]);
    const LV pw[2] = {-pr, pr};
    LV M[2], dtef[2], dlef[2], dp[2];
    for (int w = 0; w < 2; w++) {
        if (per_step) {
            dtef[w] = VLD(&h->bdtef[w][o]);
            dlef[w] = VLD(&h->bdlef[w][o]);
            dp[w] = VLD(&h->bdp[w][o]);
            M[w] = VLD(&h->bM[w][o]) + dtef[w] * (VLD(&ax->defl[w][o]) - VLD(&h->btef[w][o])) +
                   dlef[w] * (VLD(&ax->defl[2 + w][o]) - VLD(&h->blef[w][o])) +
                   dp[w] * (pw[w] - VLD(&h->bpw[w][o])) +
                   VLD(&h->bdalpha[w][o]) * (VLD(&tv->alpha[o]) - VLD(&h->balpha[o]));
        } else {
            M[w] = VLD(&wo->M[w][o]);
            dtef[w] = VLD(&wo->dtef[w][o]);
            dlef[w] = VLD(&wo->dlef[w][o]);
            dp[w] = VLD(&wo->dp[w][o]);
        }
    }
    const LV ctrl = VLD(&h->ctrl_scale[o]), dampk = VLD(&h->damp_scale[o]);
    LV Mw[2];
    for (int w = 0; w < 2; w++) {
        LV damp = dp[w] * pw[w];
        Mw[w] = ctrl * (M[w] - damp) + dampk * damp;
    }
    const LV L = Mw[SAW_SIM_LEFT] - Mw[SAW_SIM_RIGHT];
    VST(&ax->L_Nm[o], L);
    VST(&ax->bte_w[o], (dtef[0] + dtef[1]) * h0->inv_Ixx_nom);
    VST(&ax->ble_w[o], (dlef[0] + dlef[1]) * h0->inv_Ixx_nom);

    /* roll dynamics, eq. (4)/(6)-(7) */
    LV pdot = L * VLD(&h->inv_ixx[o]);
    if (sc->lat_enabled) {
        const LV beta = VLD(&x[X_BETA][o]), r_yaw = VLD(&x[X_R][o]);
        const LV rdot = sc->N_beta_per_s2 * beta + sc->N_r_per_s * r_yaw + sc->N_p_per_s * p;
        VST(&dx[X_R][o], rdot);
        VST(&dx[X_BETA][o],
            sc->Y_beta_per_s * beta - r_yaw + s->g_m_s2 / VLD(&tv->Vair[o]) * VLD(&x[X_PHI][o]));
        pdot += sc->L_beta_per_s2 * beta + sc->L_r_per_s * r_yaw + sc->ixz_over_ixx * rdot;
    } else {
        VST(&dx[X_R][o], VBC(0.0));
        VST(&dx[X_BETA][o], VBC(0.0));
    }
    VST(&dx[X_P][o], pdot);
    VST(&dx[X_PHI][o], p);
}

/* deriv on every lane (per_step: from the step's linearisation, else the provider for the
 * lanes in `lanes`). Returns the lanes whose provider failed. */
static inline __attribute__((always_inline)) unsigned LANE(deriv)(batch *b, int per_step,
                                                                  unsigned lanes, const tinput *ti,
                                                                  const vtin *tv, const lanes_d *x,
                                                                  lanes_d *dx, vaux *ax)
{
    for (int o = 0; o < LANES; o += SAW_LANE_W)
        LANE(control)(b, ti, tv, x, dx, ax, o);
    unsigned failed = 0;
    vwing wo;
    if (!per_step) {
        lanes_d pr;
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            VST(&pr[o], VLD(&x[X_P][o]) - VLD(&b->vh.pg[o]));
        memset(&wo, 0, sizeof wo);
        failed = veval_wings(b, lanes, tv, ax, pr, &wo);
    }
    for (int o = 0; o < LANES; o += SAW_LANE_W)
        LANE(dynamics)(b, per_step, tv, per_step ? NULL : &wo, x, dx, ax, o);
    return failed;
}

/* time_gust on every lane. */
static inline __attribute__((always_inline)) void LANE(time_gust)(const batch *b, const tinput *ti,
                                                                  vtin *tv)
{
    const saw_sim *s = b->sim[0];
    const vhold *h = &b->vh;
    const double k = s->sc->schedule_k;
    const LV one = VBC(1.0);
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        LV Vair = VBC(ti->Vs) - VLD(&h->ug[o]);
        Vair = VSEL(Vair < one, one, Vair);
        const LV q = 0.5 * s->rho_kg_m3 * Vair * Vair;
        VST(&tv->Vair[o], Vair);
        VST(&tv->alpha[o], VBC(ti->alpha_trim) - VLD(&h->wg[o]) / Vair);
        VST(&tv->q[o], q);
        if (k == 0)
            VST(&tv->sched[o], one);
        else if (k == 1)
            VST(&tv->sched[o], q / s->q_ref_Pa);
    }
    if (k != 0 && k != 1)
        for (int i = 0; i < LANES; i++)
            tv->sched[i] = pow(tv->q[i] / s->q_ref_Pa, k);
}

/* base_eval on the live lanes: the surfaces at t_n (the actuator states, or for ideal
 * actuators the commands of the control law), then the provider. Returns the lanes whose
 * provider failed. */
static inline __attribute__((always_inline)) unsigned LANE(base_eval)(batch *b, const tinput *ti,
                                                                      const vtin *tv)
{
    const vhold *h = &b->vh;
    _Static_assert(SAW_TABLE_NAXES == 4, "table_point's four coordinates");
    int all_lag = 1;
    for (int k = 0; k < LANES; k++)
        all_lag &= h->lag[k] != 0;
    vaux ax;
    if (all_lag) {
        for (int i = 0; i < 4; i++)
            memcpy(ax.defl[i], b->x[X_TEL + i], sizeof ax.defl[i]);
    } else {
        lanes_d dx[NX];
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            LANE(control)(b, ti, tv, b->x, dx, &ax, o);
    }
    lanes_d pr;
    for (int o = 0; o < LANES; o += SAW_LANE_W)
        VST(&pr[o], VLD(&b->x[X_P][o]) - VLD(&h->pg[o]));
    if (b->sim[0]->mode != SAW_AEROMODE_TABLE)
        return vbase_calls(b, tv, ax.defl, pr);
    /* the table: table_eval's coordinates and outputs as vectors, the queries per lane */
    lanes_d xq[5];
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        for (int i = 0; i < 4; i++)
            VST(&xq[i][o], VLD(&ax.defl[i][o]) / DEG);
        VST(&xq[4][o], VLD(&tv->alpha[o]) / DEG);
    }
    const unsigned failed = vbase_table(b, tv, xq);
    vhold *hw = &b->vh;
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        const LV prv = VLD(&pr[o]);
        const LV pw[2] = {-prv, prv};
        for (int w = 0; w < 2; w++) {
            VST(&hw->bM[w][o], VLD(&hw->bM[w][o]) + VLD(&hw->bdp[w][o]) * pw[w]);
            VST(&hw->btef[w][o], VLD(&ax.defl[w][o]));
            VST(&hw->blef[w][o], VLD(&ax.defl[2 + w][o]));
            VST(&hw->bpw[w][o], pw[w]);
        }
        VST(&hw->balpha[o], VLD(&tv->alpha[o]));
    }
    return failed;
}

/* rk4_step on every lane. Returns the lanes whose provider failed. */
static inline __attribute__((always_inline)) unsigned
LANE(rk4_step)(batch *b, int per_step, const tinput *th, const vtin *vth, const tinput *t1,
               const vtin *vt1, double dt, const lanes_d *k1)
{
    const saw_scenario *sc = b->sim[0]->sc;
    lanes_d *x = b->x;
    lanes_d xt[NX], k2[NX], k3[NX], k4[NX];
    vaux axs;
    unsigned failed = 0;
    for (int i = 0; i < NX; i++)
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            VST(&xt[i][o], VLD(&x[i][o]) + 0.5 * dt * VLD(&k1[i][o]));
    failed |= LANE(deriv)(b, per_step, b->live & ~failed, th, vth, xt, k2, &axs);
    for (int i = 0; i < NX; i++)
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            VST(&xt[i][o], VLD(&x[i][o]) + 0.5 * dt * VLD(&k2[i][o]));
    failed |= LANE(deriv)(b, per_step, b->live & ~failed, th, vth, xt, k3, &axs);
    for (int i = 0; i < NX; i++)
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            VST(&xt[i][o], VLD(&x[i][o]) + dt * VLD(&k3[i][o]));
    failed |= LANE(deriv)(b, per_step, b->live & ~failed, t1, vt1, xt, k4, &axs);
    for (int i = 0; i < NX; i++)
        for (int o = 0; o < LANES; o += SAW_LANE_W)
            VST(&x[i][o], VLD(&x[i][o]) + dt / 6 *
                                              (VLD(&k1[i][o]) + 2 * VLD(&k2[i][o]) +
                                               2 * VLD(&k3[i][o]) + VLD(&k4[i][o])));
    /* position limits are hard stops */
    const LV temin = VBC(sc->te_min_rad), temax = VBC(sc->te_max_rad);
    const LV lemin = VBC(sc->le_min_rad), lemax = VBC(sc->le_max_rad);
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        VST(&x[X_TEL][o], VCLAMP(VLD(&x[X_TEL][o]), temin, temax));
        VST(&x[X_TER][o], VCLAMP(VLD(&x[X_TER][o]), temin, temax));
        VST(&x[X_LEL][o], VCLAMP(VLD(&x[X_LEL][o]), lemin, lemax));
        VST(&x[X_LER][o], VCLAMP(VLD(&x[X_LER][o]), lemin, lemax));
    }
    return failed;
}

/* sample_metrics on every live lane at t_n = t (state b->x, derivative outputs ax), the
 * trace rows and the divergence test of saw_sim_run. */
static inline __attribute__((always_inline)) void
LANE(sample)(batch *b, long n, long N, double t, const tinput *ti, const vtin *tv, const vaux *ax)
{
    const saw_sim *s = b->sim[0];
    const saw_scenario *sc = s->sc;
    const double dt = sc->dt_s;
    const int last = n == N;
    vmet *v = &b->vm;
    const int open = lanes_windows(b, t, dt);
    const saw_sim_window *w = open ? &b->m[0]->win[b->widx] : NULL;
    if (open) {
        b->last_t = t;
        b->nsamp++;
        if (!isnan(s->v_rev))
            b->rev_margin = fmin(b->rev_margin, fabs(ti->Vs - s->v_rev) / s->v_rev);
    }
    const int settled = open && t >= w->t0_s + sc->req_settle_s;
    const LV tv_ = VBC(t), tenten = VBC(10.0);
    unsigned diverged = 0;
    for (int o = 0; o < LANES; o += SAW_LANE_W) {
        const LV p = VLD(&b->x[X_P][o]);
        const LV edeg = VABS(ti->p_ref - p) / DEG;
        const LV Vair = VLD(&tv->Vair[o]);
        VST(&v->sum_e2[o], VLD(&v->sum_e2[o]) + edeg * edeg);
        const LV me = VLD(&v->max_err[o]);
        VST(&v->max_err[o], VSEL(edeg > me, edeg, me));
        const LV pdeg = VABS(p) / DEG, mp = VLD(&v->max_p[o]);
        VST(&v->max_p[o], VSEL(pdeg > mp, pdeg, mp));
        VST(&v->v_peak[o], LANE(fmax)(VLD(&v->v_peak[o]), Vair));
        LV mt = VLD(&v->max_tef[o]), ml = VLD(&v->max_lef[o]);
        for (int i = 0; i < 2; i++) {
            mt = LANE(fmax)(mt, VABS(VLD(&ax->defl[i][o])) / DEG);
            ml = LANE(fmax)(ml, VABS(VLD(&ax->defl[2 + i][o])) / DEG);
        }
        VST(&v->max_tef[o], mt);
        VST(&v->max_lef[o], ml);
        if (!last) {
            const LV ss = VLD(&v->sat_s[o]);
            VST(&v->sat_s[o], VSEL(VLD(&ax->sat[o]) != VBC(0.0), ss + dt, ss));
        }
        if (open) {
            const LV lo = VLD(&v->last_out[o]);
            VST(&v->last_out[o], VSEL(edeg > sc->req_band * fabs(w->jump_deg_s), tv_, lo));
            VST(&v->w_vmin[o], LANE(fmin)(VLD(&v->w_vmin[o]), Vair));
            VST(&v->w_vmax[o], LANE(fmax)(VLD(&v->w_vmax[o]), Vair));
            if (settled) {
                VST(&v->w_err_after[o], LANE(fmax)(VLD(&v->w_err_after[o]), edeg));
                VST(&v->max_err_settled[o], LANE(fmax)(VLD(&v->max_err_settled[o]), edeg));
            }
        }
        /* the divergence test: !isfinite(p) || |p| > 10 */
        const LV gone =
            VSEL(VABS(p) > tenten, VBC(1.0), VSEL(p - p != VBC(0.0), VBC(1.0), VBC(0.0)));
        for (int i = 0; i < SAW_LANE_W; i++)
            diverged |= (unsigned)(gone[i] != 0) << (o + i);
    }
    lanes_sample_end(b, n, t, ti, tv, ax, diverged & b->live);
}

/* The loop of saw_sim_run over the lanes, in lockstep. */
static void LANE(run_lockstep)(batch *b, uint64_t seed, const uint64_t run[],
                               const saw_sim_dispersion disp[])
{
    saw_sim *s0 = b->sim[0];
    const saw_scenario *sc = s0->sc;
    const int per_step = s0->per_step;
    lanes_start(b, seed, run, disp);
    const int alloc = s0->strategy == SAW_STRAT_ALLOCATE;
    if (alloc)
        LANE(allocate_setup)(b);
    const double dt = sc->dt_s;
    const long N = (long)llround(sc->duration_s / dt);
    tinput t0, th, t1;
    vtin v0, vh, v1;
    saw_scenario_cursor cur; /* the time-only inputs, once per step for every lane */
    saw_scenario_cursor_init(sc, &cur);
    vaux ax;
    lanes_d k1[NX];
    for (long n = 0; n <= N && b->live; n++) {
        double t = n * dt;
        if (n == 0)
            time_base(s0, &cur, t, &t0);
        else
            t0 = t1; /* the previous step's end */
        if (s0->has_turb)
            lanes_gusts(b, n, N, t0.Vs); /* t0.Vs: saw_scenario_speed(sc, t) */
        LANE(time_gust)(b, &t0, &v0);
        if (per_step)
            lanes_failed(b, LANE(base_eval)(b, &t0, &v0));
        lanes_failed(b, LANE(deriv)(b, per_step, b->live, &t0, &v0, b->x, k1, &ax));

        LANE(sample)(b, n, N, t, &t0, &v0, &ax);
        if (n == N || !b->live)
            break;
        if (s0->stop && (n & 1023) == 0 && *s0->stop) {
            for (int k = 0; k < b->n; k++)
                if (b->live >> k & 1)
                    lane_end(b, k,
                             saw_error_set(b->err[k], SAW_E_INTR, "interrupted at t = %.3f s", t));
            break;
        }

        time_base(s0, &cur, t + 0.5 * dt, &th);
        LANE(time_gust)(b, &th, &vh);
        time_base(s0, &cur, (n + 1) * dt, &t1);
        LANE(time_gust)(b, &t1, &v1);
        lanes_failed(b, LANE(rk4_step)(b, per_step, &th, &vh, &t1, &v1, dt, k1));
        /* effectiveness for the next step: the tables at this step's start state */
        memcpy(b->vh.bte, ax.bte_w, sizeof b->vh.bte);
        memcpy(b->vh.ble, ax.ble_w, sizeof b->vh.ble);
        if (alloc)
            LANE(allocate_setup)(b);
        for (int k = 0; k < b->n; k++)
            if (b->live >> k & 1)
                b->m[k]->steps++;
    }
    for (int k = 0; k < b->n; k++)
        if (b->live >> k & 1)
            lane_end(b, k, SAW_OK);
}

#undef VLD
#undef VST
#undef VBC
#undef VSEL
#undef VABS
#undef VCLAMP
#undef LV
#undef LM
