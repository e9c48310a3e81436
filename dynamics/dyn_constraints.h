/* SPDX-License-Identifier: MIT
 * Internal to dynamics/: the constraint preparation dyn_kin_prepare calls. */
#ifndef AUVSIM_DYN_CONSTRAINTS_H
#define AUVSIM_DYN_CONSTRAINTS_H

#include "dyn.h"

/* Fill k's surface buoyancy and contact fields for state s in env (NULL:
 * the open world, everything zero). */
void dyn_constraints_prepare(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                             dyn_kin *k);

/* After a step: where a point is further past an obstacle than the
 * projection depth, move the body back along the normal and cancel the
 * point's velocity into it by an inelastic impulse (docs/constraints.md,
 * "Projection"). Returns 1 when it changed *s. Pure: same state, same bits. */
int dyn_constraints_project(const dyn_vehicle *v, const dyn_env *env, dyn_state *s);

#endif
