/* SPDX-License-Identifier: MIT
 * Obstacle contacts as `collision` events (issue 12): the one check that
 * `mission run` (after each step) and the window (at the start of each
 * step, the same state) make, so that both logs say the same. */
#include "gnc.h"

#include <math.h>
#include <string.h>

void gnc_contact_watch_init(gnc_contact_watch *w)
{
    memset(w, 0, sizeof *w);
    for (int i = 0; i < 64; i++)
        w->last_touch[i] = -INFINITY;
}

double gnc_contact_watch_step(gnc_contact_watch *w, gnc_pilot *p, const dyn_vehicle *v,
                              const dyn_state *s, const dyn_env *env, double t)
{
    if (!env || env->obstacle_count <= 0)
        return 0;
    dyn_contact_set set;
    dyn_contacts_find(v, s, env, &set);
    unsigned long long now = 0;
    double deepest = 0;
    for (int k = 0; k < set.kept; k++) {
        const dyn_contact *c = &set.c[k];
        if (c->feature != DYN_FEAT_OBSTACLE || c->obstacle < 0)
            continue;
        if (c->depth > deepest)
            deepest = c->depth;
        const unsigned long long bit = 1ull << (c->obstacle & 63);
        /* One collision until it has been clear of it for a second (a
         * hull bouncing along a wreck touches it again and again). */
        if (!(w->touched & bit) && !(now & bit) && t - w->last_touch[c->obstacle & 63] > 1.0)
            gnc_pilot_contact(p, t, c->obstacle, c->speed, c->depth);
        now |= bit;
        w->last_touch[c->obstacle & 63] = t;
    }
    w->touched = now;
    return deepest;
}
