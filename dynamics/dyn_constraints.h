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
 * Pure: same states, same bits. */
int dyn_constraints_project(const dyn_vehicle *v, const dyn_env *env, const dyn_state *s0,
                            dyn_state *s);

/* One candidate contact point against one obstacle (body point rb, world
 * point pw, world normal n out of the obstacle, penetration depth). */
typedef struct dyn_cand {
    double pw[3], rb[3], n[3];
    double depth;
    int material, point;
} dyn_cand;

/* The contact slots: the features of dyn_feature before DYN_FEAT_OBSTACLE,
 * then one per obstacle (slot DYN_FEAT_OBSTACLE + j is env->obstacles[j]). */
static inline int dyn_contact_slots(const dyn_env *env)
{
    return DYN_FEAT_OBSTACLE + (env->obstacles ? env->obstacle_count : 0);
}

/* Every point of the vehicle inside obstacle j (dyn_obstacles.c): the hull
 * sections' support points towards it (at the stations and half-way
 * between them) and the fin tips; a vehicle out of its reach costs one
 * distance test. out holds DYN_OBSTACLE_POINTS. Returns the count. */
#define DYN_OBSTACLE_POINTS (2 * DYN_MAX_STATIONS + DYN_FIN_POINTS)
int dyn_obstacle_gather(const dyn_vehicle *v, const dyn_state *s, const dyn_obstacle *o,
                        double R[3][3], dyn_cand *out);

#endif
