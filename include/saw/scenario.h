/*
 * saw/scenario.h -- a closed-loop roll scenario (docs/scenario.md): speed schedule,
 * speed disturbances, reference roll rate, turbulence, controller, actuators, trim, aero
 * mode, requirements, time step and duration, read from an INI file (libinih) and
 * validated key by key ("paper.ini:14: dt_s: must be > 0, got -1").
 *
 * A parsed scenario is plain, immutable data: the simulation (saw/sim.h) only reads it, so
 * one scenario serves every thread of a Monte Carlo run. The "random" speed disturbance
 * is drawn at parse time from its own seed (deterministic), so the default paper scenario
 * is the same run every time. Every key, unit, default and range: docs/scenario.md.
 *
 * Time functions (all evaluated at any t, no state; a caller-owned cursor makes a run's
 * queries O(1), saw_scenario_cursor_init):
 *   V_s(t)   = schedule(t) + sum of speed events(t)          [m/s]
 *   p_ref(t) = level(t) + sum of sines(t)                     [rad/s]
 * level(t) is piecewise linear in time with jumps ("steps"); the reference steps are the
 * windows over which settling is measured.
 */
#ifndef SAW_SCENARIO_H
#define SAW_SCENARIO_H

#include <stdint.h>

#include "saw/error.h"

#define SAW_SCN_MAX_SEG    32  /* speed-schedule segments */
#define SAW_SCN_MAX_LEVEL  512 /* reference level pieces after expanding square waves */
#define SAW_SCN_MAX_SINE   8   /* additive reference sines */
#define SAW_SCN_MAX_EVENT  16  /* speed disturbance events */
#define SAW_SCN_MAX_RANDOM 256 /* levels of all random speed events together */
#define SAW_SCN_MAX_GUST   8 /* discrete 1 - cos gusts (== SAW_TURB_MAX_GUSTS, asserted in sim.c) */

enum { SAW_STRAT_TE = 0, SAW_STRAT_LE, SAW_STRAT_TE_REVERSAL, SAW_STRAT_ALLOCATE, SAW_STRAT_N };
enum { SAW_AEROMODE_TABLE = 0, SAW_AEROMODE_DIRECT, SAW_AEROMODE_LINEAR, SAW_AEROMODE_N };
enum { SAW_AW_BACKCALC = 0, SAW_AW_CLAMP, SAW_AW_NONE };
enum { SAW_DERIV_MEASUREMENT = 0, SAW_DERIV_ERROR };
enum { SAW_TRIM_LIFT = 0, SAW_TRIM_FIXED };
enum { SAW_EVAL_STAGE = 0, SAW_EVAL_STEP, SAW_EVAL_AUTO };
enum { SAW_EV_PULSE = 0, SAW_EV_RANDOM };

/* Names <-> enums ("te", "le", "te-reversal", "allocate"; "table", "direct", "linear").
 * Return -1 for an unknown name. */
int saw_scenario_strategy_parse(const char *name);
const char *saw_scenario_strategy_name(int strategy);
int saw_scenario_aero_parse(const char *name);
const char *saw_scenario_aero_name(int mode);

/* One piece of the speed schedule: linear from v0 at t0 to v1 at t1 (v0 == v1 for a hold). */
typedef struct saw_scn_segment {
    double t0_s, t1_s;     /* [s] start, end */
    double v0_m_s, v1_m_s; /* [m/s] speed at start, end */
} saw_scn_segment;

/* One piece of the reference level: from t0 the level goes linearly from v0 to v1, reached
 * at t1 (t1 == t0: a step to v1), and stays there until the next piece. */
typedef struct saw_scn_level {
    double t0_s, t1_s;         /* [s] */
    double v0_rad_s, v1_rad_s; /* [rad/s] level at t0 (after the piece starts), at t1 */
    int is_step;               /* 1 if this piece is a jump (window for settling metrics) */
    double jump_rad_s;         /* [rad/s] size of the jump (v1 - level just before t0) */
} saw_scn_level;

typedef struct saw_scn_sine {
    double t0_s, t1_s; /* [s] active over [t0, t1) */
    double amp_rad_s;  /* [rad/s] amplitude */
    double period_s;   /* [s] */
} saw_scn_sine;

/* A speed disturbance added to the schedule ("turbulence event", paper §IV.B). Pulse: rises
 * linearly over rise_s from t0 to amplitude, holds, falls over rise_s to 0 at t0+duration.
 * Random: n_levels piecewise-constant levels of hold_s each, in [0, amplitude], the largest
 * exactly amplitude, joined by linear transitions of rise_s; 0 outside [t0, t0+duration). */
typedef struct saw_scn_event {
    int kind;          /* SAW_EV_PULSE or SAW_EV_RANDOM */
    double t0_s;       /* [s] start */
    double duration_s; /* [s] */
    double amp_m_s;    /* [m/s] amplitude (added airspeed; any sign for pulse) */
    double rise_s;     /* [s] ramp time of every change (>= 0) */
    double hold_s;     /* [s] random: duration of one level */
    uint64_t seed;     /* random: seed of the levels */
    int first_level;   /* random: index of its first level in saw_scenario.rnd_level */
    int n_levels;      /* random: number of levels */
} saw_scn_event;

/* A discrete 1 - cos gust (MIL-F-8785C §3.7.4), handed to saw_turb_add_gust. */
typedef struct saw_scn_gust {
    double t0_s;     /* [s] */
    double length_m; /* [m] ramp length d */
    double u_m_s;    /* [m/s] amplitude of u_g (air velocity, + forward: tail wind) */
    double w_m_s;    /* [m/s] amplitude of w_g (+ down) */
    double p_rad_s;  /* [rad/s] amplitude of p_g */
    int ramp_down;   /* 1: back to 0 over a second length d */
} saw_scn_gust;

typedef struct saw_scenario {
    char path[1024]; /* file it came from (or the name given to _parse) */

    /* [sim] */
    double dt_s;        /* [s] RK4 step (default 1e-3) */
    double duration_s;  /* [s] (default: end of the speed schedule) */
    int strategy;       /* SAW_STRAT_* (default allocate) */
    int aero;           /* SAW_AEROMODE_* (default table) */
    int aero_eval;      /* SAW_EVAL_*: aero per RK4 stage or once per step with
                           its sensitivities (default auto: step for table and
                           direct, stage for linear) */
    int refuse_offgrid; /* 1: an off-grid lookup fails the run; 0: clamp and count */
    int record_every;   /* trace every n-th step (default 1) */

    /* [aircraft]: NaN = take it from the table's attributes (or the direct wing config) */
    double mass_kg;   /* [kg] */
    double Ixx_kgm2;  /* [kg m^2] roll inertia */
    double rho_kg_m3; /* [kg/m^3] */
    double g_m_s2;    /* [m/s^2] (default 9.80665) */

    /* [trim] */
    int trim_mode;         /* SAW_TRIM_LIFT (default) or SAW_TRIM_FIXED */
    double trim_alpha_rad; /* [rad] fixed alpha (key alpha_deg, default 2) */
    double trim_dv_m_s;    /* [m/s] spacing of the precomputed trim curve (0.1) */

    /* [speed] + [segment.N] */
    double v_initial_m_s; /* [m/s] */
    int n_seg;
    saw_scn_segment seg[SAW_SCN_MAX_SEG];

    /* [event.N] */
    int n_event;
    saw_scn_event event[SAW_SCN_MAX_EVENT];
    int n_rnd;
    double rnd_level[SAW_SCN_MAX_RANDOM]; /* [-] random levels in [0, 1] (times amp_m_s) */

    /* [reference] + [reference.N] */
    double ref_initial_rad_s; /* [rad/s] level before the first piece (default 0) */
    int n_level;
    saw_scn_level level[SAW_SCN_MAX_LEVEL];
    int n_sine;
    saw_scn_sine sine[SAW_SCN_MAX_SINE];

    /* [turbulence] + [gust.N] */
    double w20_m_s;       /* [m/s] Dryden W20 (0 = none; light|moderate|severe) */
    double turb_height_m; /* [m] height above ground for the Dryden scales (100) */
    double turb_span_m;   /* [m] span b of the p_g filter (NaN = table's b_m) */
    uint64_t seed;        /* default seed of `saw-sim run` (1) */
    int n_gust;
    saw_scn_gust gust[SAW_SCN_MAX_GUST];

    /* [controller]: PID on the roll-rate error, output = commanded roll acceleration */
    double kp_per_s;   /* [1/s]     proportional gain */
    double ki_per_s2;  /* [1/s^2]   integral gain */
    double kd;         /* [-]       derivative gain */
    double tau_d_s;    /* [s]       derivative filter time constant (> 0) */
    int deriv_on;      /* SAW_DERIV_MEASUREMENT (default) or SAW_DERIV_ERROR */
    int antiwindup;    /* SAW_AW_* (default backcalc) */
    double tt_s;       /* [s]       back-calculation tracking time (default 0.1) */
    double q_ref_Pa;   /* [Pa]      reference dynamic pressure (NaN: from v_ref) */
    double v_ref_m_s;  /* [m/s]     reference speed, q_ref = rho v_ref^2 / 2 (NaN:
                          v_initial when q_ref_Pa is NaN too) */
    double schedule_k; /* [-]       effectiveness model (q/q_ref)^k of te and le */
    double eff_floor;  /* [-]       te-reversal/le: |effectiveness| floor as a
                          fraction of the reference one (default 0.1) */
    double w_te, w_le; /* [-]       allocate: weights of the least-norm split */

    /* [actuator]: per surface (4: left/right TE and LE) */
    double act_tau_s;              /* [s]     first-order lag (0 = ideal) */
    double act_rate_rad_s;         /* [rad/s] rate limit (inf allowed) */
    double te_min_rad, te_max_rad; /* [rad] TE position limits */
    double le_min_rad, le_max_rad; /* [rad] LE position limits */

    /* [linear]: eq. (7) constants for --aero linear */
    double lin_Lp_per_s;   /* [1/s]   L_p */
    double lin_Lte_per_s2; /* [1/s^2] L_delta_TE (antisymmetric TE) */
    double lin_Lle_per_s2; /* [1/s^2] L_delta_LE */

    /* [lateral]: optional eq. (6) terms */
    int lat_enabled;
    double L_beta_per_s2, L_r_per_s;            /* [1/s^2], [1/s] */
    double N_beta_per_s2, N_r_per_s, N_p_per_s; /* [1/s^2], [1/s], [1/s] */
    double Y_beta_per_s;                        /* [1/s] */
    double ixz_over_ixx;                        /* [-] */

    /* [envelope]: the flutter-speed guard (docs/scenario.md) */
    double env_margin;      /* [-] required V_F / peak airspeed (default 1.15: the 15 %
                               flutter margin of MIL-A-8870C and CS-23.629) */
    int env_strict;         /* 1 (mode = strict): refuse a scenario that needs more */
    double env_flutter_m_s; /* [m/s] V_F to use (NaN: the table's; inf: no flutter) */

    /* [requirements] */
    double req_settle_s;     /* [s] settling time (default 2) */
    double req_band;         /* [-] band as a fraction of the step (default 0.1) */
    double req_overshoot;    /* [-] overshoot as a fraction of the step (default 0.2) */
    double req_defl_max_rad; /* [rad] deflection limit for tuning (default 10 deg) */
    double req_te_margin;    /* [-] windows closer than this to V_rev lack TE authority
                                (default 0.05) */

    char *text; /* full text of the file (owned) */
} saw_scenario;

/* Parse and validate. On error returns SAW_E_IO / SAW_E_INVAL with "file:line: key: reason"
 * and leaves nothing to free. On success free with saw_scenario_free. */
int saw_scenario_load(saw_scenario *s, const char *path, saw_error *err);
int saw_scenario_parse(saw_scenario *s, const char *text, const char *name, saw_error *err);
void saw_scenario_free(saw_scenario *s); /* NULL-safe, idempotent */

/* Command-line overrides: s re-parsed from its text with each set[i].val in place of the
 * file's value of set[i].sec.key (or added), so that an option faces every check the key
 * faces in the file (--aero linear needs [linear] L_p_per_s; --dt is bounded by the step
 * count). Messages name the key "(from the command line)". On error s is unchanged. */
typedef struct saw_scenario_set {
    const char *sec, *key, *val;
} saw_scenario_set;
/* Returns SAW_OK, SAW_E_INVAL (unknown key, bad value) or SAW_E_NOMEM. */
int saw_scenario_override(saw_scenario *s, const saw_scenario_set *set, int n, saw_error *err);

/* Time functions (see top). */
double saw_scenario_speed(const saw_scenario *s, double t_s); /* [m/s] V_s(t) */
double saw_scenario_ref(const saw_scenario *s, double t_s);   /* [rad/s] p_ref(t) */

/* The same functions along a run: a cursor remembers the schedule segment and the reference
 * piece of the last query, so that a query near the last one finds its piece in O(1) rather
 * than by a search. The results are bitwise those of saw_scenario_speed / saw_scenario_ref
 * at any t, in any order. The cursor is the caller's (one per run or thread: the scenario
 * stays immutable); initialise it for s with saw_scenario_cursor_init, which checks once
 * what the searches rely on (pieces in time order), and use it only with that s. */
typedef struct saw_scenario_cursor {
    int seg, level;  /* piece of the last query */
    int ordered;     /* 1 if the pieces are in time order (else the searches are used) */
    double ev_start; /* [s] before it no event adds anything (the earliest start) */
} saw_scenario_cursor;
void saw_scenario_cursor_init(const saw_scenario *s, saw_scenario_cursor *c);
double saw_scenario_speed_at(const saw_scenario *s, saw_scenario_cursor *c, double t_s);
double saw_scenario_ref_at(const saw_scenario *s, saw_scenario_cursor *c, double t_s);
/* [m/s] smallest and largest V_s over [0, duration] (sampled at the schedule's knots and
 * every event's changes, so exact for these piecewise-linear functions). */
void saw_scenario_speed_range(const saw_scenario *s, double *vmin, double *vmax);

#endif
