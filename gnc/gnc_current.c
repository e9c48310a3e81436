/* SPDX-License-Identifier: MIT
 * Changing currents (issue 12): the mission's current field, a function of
 * time, depth and position (gnc.h's gnc_current_field), evaluated for the
 * dynamics through env->current_fn and for the navigator (only the parts the
 * mission says it knows). Pure: read from every thread at once. */
#include "gnc.h"

#include <math.h>
#include <string.h>

/* The base current at t: the `current` line at t = 0, then the keyframes. */
static void base_at(const gnc_current_field *f, double t, int known_only, double out[3])
{
    double v0[3] = {0, 0, 0};
    double t0 = 0;
    if (!known_only || f->base_known)
        memcpy(v0, f->base, sizeof v0);
    for (int k = 0; k < f->nkeys; k++) {
        if (known_only && !f->key_known[k])
            continue; /* the navigator does not know of this change */
        double v1[3];
        memcpy(v1, f->key_v[k], sizeof v1);
        const double t1 = f->key_t[k];
        if (t < t1) {
            const double a = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
            for (int i = 0; i < 3; i++)
                out[i] = v0[i] + (a > 0 ? a : 0) * (v1[i] - v0[i]);
            return;
        }
        memcpy(v0, v1, sizeof v0);
        t0 = t1;
    }
    memcpy(out, v0, sizeof v0);
}

static double depth_scale(const gnc_current_field *f, double z)
{
    if (f->nlayers == 0)
        return 1.0;
    if (z <= f->layer_z[0])
        return f->layer_s[0];
    for (int k = 1; k < f->nlayers; k++)
        if (z < f->layer_z[k]) {
            const double a = (z - f->layer_z[k - 1]) / (f->layer_z[k] - f->layer_z[k - 1]);
            return f->layer_s[k - 1] + a * (f->layer_s[k] - f->layer_s[k - 1]);
        }
    return f->layer_s[f->nlayers - 1];
}

void gnc_current_eval(const gnc_current_field *f, double t, const double pos[3], int known_only,
                      double out[3])
{
    double c[3];
    base_at(f, t, known_only, c);
    for (int k = 0; k < f->ntides; k++) {
        const struct gnc_tide *td = &f->tide[k];
        if (known_only && !td->known)
            continue;
        const double a = sin(2 * DYN_PI * t / td->period + td->phase);
        c[0] += a * td->a[0];
        c[1] += a * td->a[1];
    }
    for (int k = 0; k < f->njets; k++) {
        const struct gnc_jet *j = &f->jet[k];
        if (known_only && !j->known)
            continue;
        /* distance from the axis: the component across its direction */
        const double dx = pos[0] - j->x, dy = pos[1] - j->y;
        const double d = -dx * j->dir[1] + dy * j->dir[0];
        double sp = j->speed * exp(-(d / j->width) * (d / j->width));
        if (j->period > 0)
            sp *= sin(2 * DYN_PI * t / j->period + j->phase);
        c[0] += sp * j->dir[0];
        c[1] += sp * j->dir[1];
    }
    const double s = !known_only || f->layers_known ? depth_scale(f, pos[2]) : 1.0;
    out[0] = s * c[0];
    out[1] = s * c[1];
    out[2] = c[2];
}

void gnc_current_fn(void *ctx, double t, const double pos[3], double out[3])
{
    gnc_current_eval(ctx, t, pos, 0, out);
}
