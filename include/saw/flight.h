/*
 * saw/flight.h -- a closed-loop run or a Monte Carlo batch of a scenario file behind one
 * call, with the results as flat arrays and named scalars: the form that the language
 * bindings (tools/python, tools/octave; docs/bindings.md) call without mirroring saw's
 * structs. The runs are exactly those of `saw-sim run` and `saw-sim mc`: the same scenario
 * parsing and overrides, the same simulation, the same numbers.
 *
 * Aerodynamics: a table (or the scenario's sim.aero = linear, which needs none). Direct
 * solves need the generator library and are not offered here (saw-sim run --aero direct).
 *
 * Overrides are "section.key=value" strings, applied as saw_scenario_override applies the
 * command line's, so each value faces every check the key faces in the file.
 *
 * Life cycle:
 *   saw_flight_create(&f, table, "tables/paper.ini", overrides, n, "allocate", &err);
 *   saw_flight_run(f, -1, 0, &err);      as many times as wanted (seed, run index)
 *   saw_flight_rows(f), saw_flight_trace(f), saw_flight_summary_value(f, i), ...
 *   saw_flight_free(f);
 */
#ifndef SAW_FLIGHT_H
#define SAW_FLIGHT_H

#include <stddef.h>
#include <stdint.h>

#include "saw/error.h"
#include "saw/mc.h"
#include "saw/scenario.h"
#include "saw/sim.h"
#include "saw/table.h"

typedef struct saw_flight saw_flight; /* opaque: scenario, sim, trace buffer, metrics */

/* Load the scenario at scenario_path, apply the overrides, and build the simulation on t
 * (may be NULL when the scenario's aero is linear; shared, must outlive f). strategy: "te",
 * "le", "te-reversal", "allocate" or NULL for the scenario's. Errors as saw_scenario_load,
 * saw_scenario_override and saw_sim_create report them. */
int saw_flight_create(saw_flight **out, const saw_table *t, const char *scenario_path,
                      const char *const *overrides, int n_overrides, const char *strategy,
                      saw_error *err);
void saw_flight_free(saw_flight *f); /* NULL-safe */

/* One run: seed < 0 takes the scenario's turbulence seed; run is the stream index. Fails
 * as saw_sim_run does (a refused lookup); the trace and metrics then hold the run up to
 * the failure. */
int saw_flight_run(saw_flight *f, int64_t seed, uint64_t run, saw_error *err);

/* The last run's trace: rows of SAW_SIM_NCOL doubles (saw_sim_column_names), row-major. */
size_t saw_flight_rows(const saw_flight *f);
const double *saw_flight_trace(const saw_flight *f);

const saw_scenario *saw_flight_scenario(const saw_flight *f);
const saw_sim *saw_flight_sim(const saw_flight *f);
const saw_sim_metrics *saw_flight_metrics(const saw_flight *f);

/* The last run's scalar metrics by name, in the order and with the names of `saw-sim run
 * --json` (rms_err_deg_s, ..., bad_cells; booleans as 0/1, counts as doubles). */
int saw_flight_summary_count(void);
const char *saw_flight_summary_name(int i); /* NULL if out of range */
double saw_flight_summary_value(const saw_flight *f, int i);

/* The last run's reference-step windows: n rows of saw_flight_window_count() fields named
 * as in `saw-sim run --json`'s step_windows (t0_s, ..., tracked). */
int saw_flight_window_count(void);
const char *saw_flight_window_name(int j); /* NULL if out of range */
int saw_flight_windows(const saw_flight *f);
double saw_flight_window_value(const saw_flight *f, int w, int j);

/* A Monte Carlo batch as `saw-sim mc` runs it: the scenario with its overrides, strategy
 * (NULL: the scenario's), runs >= 1, seed (< 0: the scenario's turbulence seed), threads
 * (0: the OpenMP default; the results do not depend on it), cv[SAW_MC_NDISP] (NULL: no
 * dispersion), w20_m_s (NaN: the scenario's turbulence; else the W20 of --turbulence),
 * envelope_max time samples of the p(t) envelope. The result is saw_mc_run's; read it
 * with the accessors below and free it with saw_mc_result_free. */
int saw_flight_mc(saw_mc_result **out, const saw_table *t, const char *scenario_path,
                  const char *const *overrides, int n_overrides, const char *strategy, long runs,
                  int64_t seed, int threads, const double *cv, double w20_m_s, int envelope_max,
                  saw_error *err);

long saw_flight_mc_runs(const saw_mc_result *r, long *n_ok);
const double *saw_flight_mc_metric(const saw_mc_result *r, int k); /* [runs], SAW_MC_* */
const double *saw_flight_mc_disp(const saw_mc_result *r, int k);   /* [runs], SAW_MC_D_* */
const int32_t *saw_flight_mc_status(const saw_mc_result *r);       /* [runs] */
double saw_flight_mc_stat(const saw_mc_result *r, int k, int s);   /* SAW_MC_MEAN, ... */
long saw_flight_mc_worst(const saw_mc_result *r, int k);
/* Envelope: returns n_env; *t [s], *ref [deg/s] and env[SAW_MC_NENV] [deg/s] point into r. */
int saw_flight_mc_envelope(const saw_mc_result *r, const double **t, const double **ref,
                           const double *env[SAW_MC_NENV]);
double saw_flight_mc_v_rev(const saw_mc_result *r);            /* [m/s] NaN: none */
const char *saw_flight_mc_first_error(const saw_mc_result *r); /* "" if every run passed */

#endif
