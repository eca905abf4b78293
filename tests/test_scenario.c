/*
 * test_scenario.c -- the scenario INI parser and its time functions (runtime/scenario.c).
 * The paper scenario first (its four stages as the paper states them), then each kind of
 * piece, then every kind of bad input with the exact file:line: key: reason message.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>

#include "saw/scenario.h"

#include "saw/units.h" /* DEG */

Test(scenario, paper_stages_of_section_IV_B)
{
    saw_scenario s;
    saw_error err = {0};
    cr_assert_eq(saw_scenario_load(&s, "tables/paper.ini", &err), SAW_OK, "%s", err.msg);
    cr_expect_float_eq(s.duration_s, 50.0, 1e-12);
    cr_expect_float_eq(s.dt_s, 1e-3, 1e-15);
    cr_expect_eq(s.strategy, SAW_STRAT_ALLOCATE);
    cr_expect_eq(s.n_seg, 4);
    /* stage 1: 40 m/s constant */
    cr_expect_float_eq(saw_scenario_speed(&s, 0), 40, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 9.99), 40, 1e-12);
    /* stages 2-3: two accelerations of different rates to 60 m/s */
    cr_expect_float_eq(saw_scenario_speed(&s, 15), 45, 1e-9);
    cr_expect_float_eq(saw_scenario_speed(&s, 20), 50, 1e-9);
    cr_expect_float_eq(saw_scenario_speed(&s, 22.5), 55, 1e-9);
    cr_expect_float_eq(saw_scenario_speed(&s, 25), 60, 1e-9);
    /* stage 4: the constant turbulence to 65 m/s for about 20 s */
    cr_expect_float_eq(saw_scenario_speed(&s, 30), 65, 1e-9);
    cr_expect_float_eq(saw_scenario_speed(&s, 44), 65, 1e-9);
    /* and the abrupt random one, up to exactly 72 m/s */
    double lo, hi;
    saw_scenario_speed_range(&s, &lo, &hi);
    cr_expect_float_eq(lo, 40, 1e-9);
    cr_expect_float_eq(hi, 72, 1e-9);
    double vmax = 0;
    for (double t = 46; t < 50; t += 1e-3)
        vmax = fmax(vmax, saw_scenario_speed(&s, t));
    cr_expect_float_eq(vmax, 72, 1e-9);
    /* Fig. 7 reference: +-2 deg/s, 10 steps */
    int steps = 0;
    for (int i = 0; i < s.n_level; i++)
        steps += s.level[i].is_step;
    cr_expect_eq(steps, 10);
    cr_expect_float_eq(saw_scenario_ref(&s, 1), 2 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 6), -2 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 49.9), -2 * DEG, 1e-15);
    saw_scenario_free(&s);
}

Test(scenario, random_event_is_deterministic_and_reaches_its_amplitude)
{
    saw_scenario a, b;
    saw_error err = {0};
    cr_assert_eq(saw_scenario_load(&a, "tables/paper.ini", &err), SAW_OK, "%s", err.msg);
    cr_assert_eq(saw_scenario_load(&b, "tables/paper.ini", &err), SAW_OK, "%s", err.msg);
    cr_assert_eq(a.n_rnd, 8);
    double mx = 0;
    for (int i = 0; i < a.n_rnd; i++) {
        cr_expect_eq(a.rnd_level[i], b.rnd_level[i]);
        cr_expect(a.rnd_level[i] >= 0 && a.rnd_level[i] <= 1);
        mx = fmax(mx, a.rnd_level[i]);
    }
    cr_expect_eq(mx, 1.0);
    saw_scenario_free(&a);
    saw_scenario_free(&b);
}

static const char *base = "[speed]\ninitial_m_s = 30\n[sim]\nduration_s = 20\n";

static void parse_ok(saw_scenario *s, const char *extra)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s%s", base, extra);
    saw_error err = {0};
    cr_assert_eq(saw_scenario_parse(s, buf, "t.ini", &err), SAW_OK, "%s", err.msg);
}

Test(scenario, ramp_by_acceleration_and_by_duration)
{
    saw_scenario s;
    parse_ok(&s, "[segment.2]\nkind = ramp\nspeed_m_s = 50\nduration_s = 4\n"
                 "[segment.1]\nkind = ramp\nspeed_m_s = 40\naccel_m_s2 = 2.5\n");
    /* sorted by number: 30 -> 40 at 2.5 m/s^2 (4 s), then 40 -> 50 in 4 s, then held */
    cr_expect_float_eq(s.seg[0].t1_s, 4, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 2), 35, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 6), 45, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 15), 50, 1e-12);
    saw_scenario_free(&s);
}

Test(scenario, reference_ramp_step_sine)
{
    saw_scenario s;
    parse_ok(&s, "[reference]\ninitial_deg_s = 1\n"
                 "[reference.1]\nkind = ramp\nt_s = 2\nduration_s = 2\nvalue_deg_s = 3\n"
                 "[reference.2]\nkind = step\nt_s = 5\nvalue_deg_s = -1\n"
                 "[reference.3]\nkind = sine\nt_s = 10\nduration_s = 4\namplitude_deg_s = 2\n"
                 "period_s = 4\n");
    cr_expect_float_eq(saw_scenario_ref(&s, 1), 1 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 3), 2 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 4.5), 3 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 5), -1 * DEG, 1e-15);
    cr_expect_float_eq(saw_scenario_ref(&s, 11), (-1 + 2) * DEG, 1e-14);
    cr_expect_float_eq(saw_scenario_ref(&s, 14.5), -1 * DEG, 1e-15);
    cr_expect_eq(s.level[1].is_step, 1);
    cr_expect_float_eq(s.level[1].jump_rad_s, -4 * DEG, 1e-15);
    saw_scenario_free(&s);
}

Test(scenario, pulse_event_and_turbulence_levels)
{
    saw_scenario s;
    parse_ok(&s, "[event.1]\nkind = pulse\nt_s = 2\nduration_s = 4\namplitude_m_s = -6\n"
                 "rise_s = 1\n[turbulence]\nintensity = severe\n"
                 "[gust.1]\nt_s = 3\nlength_m = 30\nw_m_s = 2\nramp_down = yes\n");
    cr_expect_float_eq(saw_scenario_speed(&s, 2.5), 27, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 4), 24, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 5.5), 27, 1e-12);
    cr_expect_float_eq(saw_scenario_speed(&s, 7), 30, 1e-12);
    cr_expect_float_eq(s.w20_m_s, 45 * 1852.0 / 3600.0, 1e-12); /* MIL-F-8785C: 45 kt */
    cr_expect_eq(s.n_gust, 1);
    cr_expect_eq(s.gust[0].ramp_down, 1);
    double lo, hi;
    saw_scenario_speed_range(&s, &lo, &hi);
    cr_expect_float_eq(lo, 24, 1e-9);
    cr_expect_float_eq(hi, 30, 1e-9);
    saw_scenario_free(&s);
}

/* ---- bad input: the whole message, with file and line ---- */

static void expect_error(const char *text, int code, const char *msg)
{
    saw_scenario s;
    saw_error err = {0};
    int rc = saw_scenario_parse(&s, text, "t.ini", &err);
    cr_expect_eq(rc, code, "for %s: rc %d (%s)", msg, rc, err.msg);
    cr_expect(strstr(err.msg, msg) != NULL, "expected '%s', got '%s'", msg, err.msg);
    cr_expect_null(s.text);
}

/* A run's schedule, events and reference of every kind (ramps both ways, a hold, a pulse, a
 * random event, a ramp, a step, a sine, a square wave). */
static const char *const cursor_text = "[sim]\n"
                                       "dt_s = 0.001\n"
                                       "duration_s = 12\n"
                                       "strategy = allocate\n"
                                       "[trim]\n"
                                       "mode = lift\n"
                                       "[speed]\n"
                                       "initial_m_s = 45\n"
                                       "[segment.1]\n"
                                       "kind = ramp\n"
                                       "speed_m_s = 55\n"
                                       "duration_s = 3\n"
                                       "[segment.2]\n"
                                       "kind = hold\n"
                                       "duration_s = 2\n"
                                       "[segment.3]\n"
                                       "kind = ramp\n"
                                       "speed_m_s = 42\n"
                                       "accel_m_s2 = 3\n"
                                       "[event.1]\n"
                                       "kind = pulse\n"
                                       "t_s = 1\n"
                                       "duration_s = 3\n"
                                       "amplitude_m_s = -4\n"
                                       "rise_s = 0.5\n"
                                       "[event.2]\n"
                                       "kind = random\n"
                                       "t_s = 6\n"
                                       "duration_s = 3\n"
                                       "amplitude_m_s = 6\n"
                                       "hold_s = 0.4\n"
                                       "rise_s = 0.1\n"
                                       "seed = 3\n"
                                       "[reference]\n"
                                       "initial_deg_s = 1\n"
                                       "[reference.1]\n"
                                       "kind = ramp\n"
                                       "t_s = 0.5\n"
                                       "duration_s = 1\n"
                                       "value_deg_s = 4\n"
                                       "[reference.2]\n"
                                       "kind = step\n"
                                       "t_s = 2\n"
                                       "value_deg_s = -3\n"
                                       "[reference.3]\n"
                                       "kind = sine\n"
                                       "t_s = 3\n"
                                       "duration_s = 5\n"
                                       "amplitude_deg_s = 1.5\n"
                                       "period_s = 0.7\n"
                                       "[reference.4]\n"
                                       "kind = square\n"
                                       "t_s = 5\n"
                                       "duration_s = 6\n"
                                       "amplitude_deg_s = 2\n"
                                       "period_s = 2\n"
                                       "[controller]\n"
                                       "kp_per_s = 30\n"
                                       "ki_per_s2 = 150\n"
                                       "tau_d_s = 0.01\n"
                                       "tt_s = 0.1\n"
                                       "v_ref_m_s = 45\n"
                                       "[actuator]\n"
                                       "tau_s = 0.02\n"
                                       "rate_deg_s = 200\n"
                                       "te_min_deg = -10\n"
                                       "te_max_deg = 10\n"
                                       "le_min_deg = -10\n"
                                       "le_max_deg = 10\n";

/* The cursor's functions against the searching ones at times t0 + k dt for k = 0..n-1 (dt
 * may be negative) and at pseudo-random times: the same bits, whatever the order. */
static int cursor_mismatches(const saw_scenario *s, saw_scenario_cursor *c, double t0, double dt,
                             int n)
{
    int bad = 0;
    uint64_t x = 12345;
    for (int k = 0; k < 2 * n; k++) {
        double t = t0 + k * dt;
        if (k >= n) { /* LCG over [-1, duration + 1] */
            x = x * 6364136223846793005ULL + 1442695040888963407ULL;
            t = -1 + (double)(x >> 11) * 0x1.0p-53 * (s->duration_s + 2);
        }
        double v = saw_scenario_speed(s, t), vc = saw_scenario_speed_at(s, c, t);
        double r = saw_scenario_ref(s, t), rc = saw_scenario_ref_at(s, c, t);
        bad += memcmp(&v, &vc, sizeof v) != 0;
        bad += memcmp(&r, &rc, sizeof r) != 0;
    }
    return bad;
}

Test(scenario, cursor_gives_the_searches_bits_in_any_order)
{
    saw_scenario s, u, p;
    saw_error err = {0};
    cr_assert_eq(saw_scenario_parse(&s, cursor_text, "cursor.ini", &err), SAW_OK, "%s", err.msg);
    cr_assert_eq(saw_scenario_load(&p, "tables/paper.ini", &err), SAW_OK, "%s", err.msg);
    /* a ramp of 1e-13 s, then a step within the 1e-12 s the loader tolerates before its end:
     * the pieces are out of time order, and the cursor must fall back to the searches */
    char text[4096];
    snprintf(text, sizeof text,
             "%s[reference.5]\nkind = ramp\nt_s = 11.5\nduration_s = 1e-13\nvalue_deg_s = 2\n"
             "[reference.6]\nkind = step\nt_s = 11.4999999999996\nvalue_deg_s = -1\n",
             cursor_text);
    cr_assert_eq(saw_scenario_parse(&u, text, "unordered.ini", &err), SAW_OK, "%s", err.msg);
    const saw_scenario *all[3] = {&s, &p, &u};
    for (int i = 0; i < 3; i++) {
        saw_scenario_cursor c;
        saw_scenario_cursor_init(all[i], &c);
        cr_expect_eq(c.ordered, i < 2, "scenario %d", i);
        double d = all[i]->duration_s, h = 0.5e-3;
        int n = (int)((d + 0.2) / h);
        cr_expect_eq(cursor_mismatches(all[i], &c, -0.1, h, n), 0, "scenario %d forward", i);
        cr_expect_eq(cursor_mismatches(all[i], &c, d + 0.1, -h, n), 0, "scenario %d backward", i);
        /* exactly at every knot and one ulp either side */
        saw_scenario_cursor k;
        saw_scenario_cursor_init(all[i], &k);
        int bad = 0;
        for (int j = 0; j < all[i]->n_seg + all[i]->n_level; j++) {
            double t =
                j < all[i]->n_seg ? all[i]->seg[j].t1_s : all[i]->level[j - all[i]->n_seg].t0_s;
            double ts[3] = {nextafter(t, -INFINITY), t, nextafter(t, INFINITY)};
            for (int q = 0; q < 3; q++)
                bad += cursor_mismatches(all[i], &k, ts[q], 0, 1);
        }
        cr_expect_eq(bad, 0, "scenario %d at the knots", i);
    }
    saw_scenario_free(&s);
    saw_scenario_free(&p);
    saw_scenario_free(&u);
}

Test(scenario, bad_input_names_file_line_key_and_what_is_legal)
{
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\ndt_s = -1\n", SAW_E_INVAL,
                 "t.ini:5: sim.dt_s: must be > 0, got '-1'");
    expect_error("[speed]\ninitial_m_s = 40\nfoo = 1\n[sim]\nduration_s = 1\n", SAW_E_INVAL,
                 "t.ini:3: speed.foo: unknown key");
    expect_error("[speed]\ninitial_m_s = 4O\n[sim]\nduration_s = 1\n", SAW_E_INVAL,
                 "t.ini:2: speed.initial_m_s: expected a number, got '4O'");
    expect_error("[sim]\nduration_s = 1\n", SAW_E_INVAL, "t.ini: speed.initial_m_s: required");
    expect_error("[speed]\ninitial_m_s = 40\n", SAW_E_INVAL,
                 "sim.duration_s: required (no [segment.N] to take it from)");
    expect_error("[speed]\ninitial_m_s = 40\n[segment.1]\nkind = ramp\nspeed_m_s = 50\n"
                 "duration_s = 3\naccel_m_s2 = 1\n",
                 SAW_E_INVAL, "t.ini:4: segment.1: give exactly one of duration_s, accel_m_s2");
    expect_error("[speed]\ninitial_m_s = 40\n[segment.1]\nkind = climb\n", SAW_E_INVAL,
                 "t.ini:4: segment.1.kind: must be one of hold, ramp, got 'climb'");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 9\n"
                 "[reference.1]\nkind = ramp\nt_s = 2\nduration_s = 3\nvalue_deg_s = 1\n"
                 "[reference.2]\nkind = step\nt_s = 4\nvalue_deg_s = 0\n",
                 SAW_E_INVAL, "t.ini:12: reference.2.t_s: must be >= 5 (end of reference.1)");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\nstrategy = fast\n", SAW_E_INVAL,
                 "t.ini:5: sim.strategy: must be one of te, le, te-reversal, allocate, got "
                 "'fast'");
    expect_error("[speed]\ninitial_m_s = 40\ninitial_m_s = 41\n", SAW_E_INVAL,
                 "t.ini:3: speed.initial_m_s: duplicate key (first on line 2)");
    expect_error("[speed]\ninitial_m_s = 40\nthis line has no equals sign\n", SAW_E_INVAL,
                 "t.ini:3: syntax error");
    expect_error("[speed]\ninitial_m_s = 40\n[segment.x]\nkind = hold\n", SAW_E_INVAL,
                 "t.ini:4: [segment.x]: section number must be an integer >= 1");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[actuator]\n"
                 "te_min_deg = 1\n",
                 SAW_E_INVAL, "t.ini:6: actuator.te_min_deg: need min < 0 < max");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[event.1]\nkind = random\n"
                 "t_s = 0\nduration_s = 1\namplitude_m_s = 3\nhold_s = 0.1\nrise_s = 0.2\n",
                 SAW_E_INVAL, "t.ini:11: event.1.rise_s: must be <= hold_s, got '0.2'");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\ndt_s = 2\n", SAW_E_INVAL,
                 "t.ini:5: sim.dt_s: must not exceed sim.duration_s");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\naero = linear\n", SAW_E_INVAL,
                 "linear.L_p_per_s: required (sim.aero = linear)");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[linear]\nL_p_per_s = 2\n",
                 SAW_E_INVAL, "t.ini:6: linear.L_p_per_s: must be < 0 (roll damping)");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = inf\n", SAW_E_INVAL,
                 "t.ini:4: sim.duration_s: must be finite, got 'inf'");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[turbulence]\n"
                 "intensity = light\nw20_m_s = 3\n",
                 SAW_E_INVAL, "t.ini:7: turbulence: give intensity or w20_m_s, not both");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[turbulence]\n"
                 "height_m = 400\n",
                 SAW_E_INVAL, "t.ini:6: turbulence.height_m: must be <= 304.8");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\n[requirements]\n"
                 "band = 1.5\n",
                 SAW_E_INVAL, "t.ini:6: requirements.band: must be in (0, 1), got '1.5'");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 1\nrecord_every = 0\n",
                 SAW_E_INVAL, "t.ini:5: sim.record_every: expected an integer in [1, 1000000]");
}

Test(scenario, infinite_rate_limit_is_allowed)
{
    saw_scenario s;
    parse_ok(&s, "[actuator]\nrate_deg_s = inf\ntau_s = 0\n");
    cr_expect(isinf(s.act_rate_rad_s));
    cr_expect_eq(s.act_tau_s, 0);
    saw_scenario_free(&s);
}

Test(scenario, missing_file_is_an_io_error_with_its_path)
{
    saw_scenario s;
    saw_error err = {0};
    cr_expect_eq(saw_scenario_load(&s, "tables/no-such-scenario.ini", &err), SAW_E_IO);
    cr_expect(strstr(err.msg, "tables/no-such-scenario.ini: cannot open"), "%s", err.msg);
}

Test(scenario, names_round_trip)
{
    for (int i = 0; i < SAW_STRAT_N; i++)
        cr_expect_eq(saw_scenario_strategy_parse(saw_scenario_strategy_name(i)), i);
    for (int i = 0; i < SAW_AEROMODE_N; i++)
        cr_expect_eq(saw_scenario_aero_parse(saw_scenario_aero_name(i)), i);
    cr_expect_eq(saw_scenario_strategy_parse("TE"), -1);
}

Test(scenario, fuzz_regressions_default_keys_and_huge_counts)
{
    /* dt_s left at its default while the schedule is shorter than it, or absurdly long:
     * the message names the key that was written (once a NULL-entry crash) */
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 0.0001\n", SAW_E_INVAL,
                 "t.ini:4: sim.duration_s: must be >= sim.dt_s (default 0.001)");
    expect_error("[speed]\ninitial_m_s = 40\n[segment.1]\nkind = ramp\n"
                 "speed_m_s = 5055555555555555555555555555\naccel_m_s2 = 1\n",
                 SAW_E_INVAL, "sim.duration_s: the schedule lasts");
    /* a square wave or random event with more steps than fit: refused, no int overflow */
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 10\n[reference.1]\n"
                 "kind = square\nt_s = 0\nduration_s = 8e300\namplitude_deg_s = 2\n"
                 "period_s = 1e-300\n",
                 SAW_E_INVAL, "reference.1.period_s: too many steps (duration/period)");
    expect_error("[speed]\ninitial_m_s = 40\n[sim]\nduration_s = 10\n[event.1]\nkind = random\n"
                 "t_s = 0\nduration_s = 1e300\namplitude_m_s = 3\nhold_s = 1e-300\n",
                 SAW_E_INVAL, "event.1.hold_s: too many random levels");
}
