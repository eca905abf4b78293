/*
 * saw/direct.h -- the simulation's aerodynamics from direct aeroelastic solves (saw/aero.h)
 * instead of the tables: a saw_sim_aero provider (saw/sim.h) for `--aero direct` and for
 * `saw-sim validate`. Lives in the generator library (it needs the solver); the runtime
 * library knows only the abstract provider.
 *
 * Each query solves the right semi-wing at (tef, lef, alpha, V) with the roll-rate input p_w
 * (aero.h's p_rad_s: +p_w y/V at station y), warm-started from the last converged solution
 * of the same wing. A point that is not converged (diverged, stalled, max_iter) fails the
 * query with SAW_E_NOCONV and its reason. Slow by design (one Newton solve per query): the
 * simulation evaluates it once per step by default (sim.aero_eval = auto).
 *
 * The solver factors the panel method of every new (tef, lef) pair it meets; those
 * factorizations are made (and allocated) inside the solver, so unlike the table provider
 * this one allocates in the step loop. That is the price of the reference path.
 */
#ifndef SAW_DIRECT_H
#define SAW_DIRECT_H

#include <stdint.h>

#include "saw/config.h"
#include "saw/error.h"
#include "saw/sim.h"

typedef struct saw_direct saw_direct; /* opaque: model, solver, warm starts, counters */

/* Build the model and a solver of the wing and fill *aero (eval, ctx, domain: the config's
 * [grid] alpha range, limits from [controls], mass, Ixx, rho, span from the config). The
 * wing must outlive d. One saw_direct per simulation (per thread). */
int saw_direct_create(saw_direct **out, const saw_wing *wing, saw_sim_aero *aero,
                      saw_error *err);
void saw_direct_free(saw_direct *d); /* NULL-safe */

/* Solves done and total solver iterations since the last run started (saw_sim_run resets
 * the provider's counters; for benchmarks and reports). */
uint64_t saw_direct_solves(const saw_direct *d, uint64_t *iterations);

#endif
