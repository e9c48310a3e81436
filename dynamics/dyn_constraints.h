/* SPDX-License-Identifier: MIT
 * Internal to dynamics/: the constraint preparation dyn_kin_prepare calls. */
#ifndef AUVSIM_DYN_CONSTRAINTS_H
#define AUVSIM_DYN_CONSTRAINTS_H

#include "dyn.h"

/* Fill k's surface buoyancy and contact fields for state s in env (NULL:
 * the open world, everything zero). */
void dyn_constraints_prepare(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                             dyn_kin *k);

/* After a step from s0 (may be NULL) to *s: the contact solver. Where a
 * point is further past an obstacle than its material's slop, move the body
 * back along the normal, and give the obstacle's contact pattern a
 * restitution and friction impulse (sand, rock, concrete) or cancel the
 * point's normal velocity (silt and the ceiling's backstops)
 * (docs/constraints.md, "Hard contacts"). Returns 1 when it changed *s.
 * under (may be NULL) gets the floor under the body origin of the final *s
 * where the floor is within the vehicle's reach (dyn_forces.floor), else
 * `sampled` 0. Pure: same states, same bits. */
int dyn_constraints_project(const dyn_vehicle *v, const dyn_env *env, const dyn_state *s0,
                            dyn_state *s, dyn_floor_sample *under);

#endif
