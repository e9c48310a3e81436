/* SPDX-License-Identifier: MIT
 * auvsim stress --missions: seeded random missions (internal to app/). */
#ifndef AUVSIM_APP_STRESS_MISSIONS_H
#define AUVSIM_APP_STRESS_MISSIONS_H

#include "dyn.h"
#include "gnc.h"
#include "wld.h"

#include <stdint.h>

/* splitmix64, the stress test's own generator (no rand()): the next 64
 * bits of state s, and a double uniform in [lo, hi) from them. The vehicles'
 * starts (cmd_stress.c) and the missions draw from it. */
uint64_t stress_rng_next(uint64_t *s);
double stress_rng_uniform(uint64_t *s, double lo, double hi);

/* A random mission in world w from state `from`, about `seconds` long:
 * gotos at random depths or altitudes (floor worlds: min_altitude 3 m),
 * loiters, a surface at the end; truth or dead-reckoning navigation. The
 * same rng state gives the same mission. 0, or -1 with err. */
int stress_mission_make(const wld_world *w, const dyn_vehicle *v, uint64_t *rng,
                        const dyn_state *from, double seconds, gnc_mission *m, gnc_error *err);

#endif
