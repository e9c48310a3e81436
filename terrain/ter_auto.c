/* SPDX-License-Identifier: MIT
 * ter_auto.c: the thesis's auto_resolution() (IV.B.4) as pure functions.
 * Horizon: doubles each time the altitude above the floor doubles past alt0,
 * halves near steep terrain; a hysteresis band around every threshold keeps
 * it from flickering. Levels: more levels when the smoothed frame time is
 * over the target band, fewer when under it, at most one change per
 * min_dwell_s, and fewer only when the predicted frame (scaled by the
 * formula's vertex ratio) still meets the target. */
#include "ter.h"

#include <math.h>

ter_auto_params ter_auto_default(void)
{
    ter_auto_params p = {64, 1024, 50.0, 0.15, 0.35, 1, 8, 1000.0 / 60.0, 0.2, 0.2, 1.0};
    return p;
}

static int ilog2(int x)
{
    int k = 0;
    while ((1 << (k + 1)) <= x)
        k++;
    return k;
}

int ter_auto_horizon(const ter_auto_params *p, int current, double altitude, double slope)
{
    int kmax = ilog2(p->h_max) - ilog2(p->h_min);
    if (kmax < 0)
        kmax = 0;
    int k = current >= p->h_min ? ilog2(current) - ilog2(p->h_min) : 0;
    if (k > kmax)
        k = kmax;
    if (!(altitude >= 0))
        altitude = 0;
    double a = slope > p->steep_slope ? 0.5 * altitude : altitude;
    /* level k holds for a in [alt0 2^(k-1), alt0 2^k) (k = 0: below alt0) */
    while (k < kmax && a >= p->alt0 * ldexp(1.0, k) * (1 + p->hysteresis))
        k++;
    while (k > 0 && a < p->alt0 * ldexp(1.0, k - 1) * (1 - p->hysteresis))
        k--;
    return p->h_min << k;
}

ter_auto_state ter_auto_step(const ter_auto_params *p, ter_auto_state s, double altitude,
                             double slope, double frame_ms, double dt_s)
{
    s.horizon = ter_auto_horizon(p, s.horizon, altitude, slope);
    if (!(s.ema_ms > 0))
        s.ema_ms = frame_ms;
    else if (frame_ms == frame_ms)
        s.ema_ms += p->ema_alpha * (frame_ms - s.ema_ms);
    s.since_change_s += dt_s;
    /* the thesis's core at least 4 posts: r0 = horizon / 2^(L-1) >= 4 */
    int lmax_h = ilog2(s.horizon) - 1;
    int lmax = p->l_max < lmax_h ? p->l_max : lmax_h;
    if (lmax < p->l_min)
        lmax = p->l_min;
    if (s.levels > lmax) {
        s.levels = lmax;
        s.since_change_s = 0;
    }
    if (s.levels < p->l_min)
        s.levels = p->l_min;
    if (s.since_change_s >= p->min_dwell_s) {
        if (s.ema_ms > p->target_ms * (1 + p->band) && s.levels < lmax) {
            s.levels++;
            s.since_change_s = 0;
        } else if (s.ema_ms < p->target_ms * (1 - p->band) && s.levels > p->l_min &&
                   s.ema_ms * 4.0 * (3 * s.levels - 2) / (3 * s.levels + 1) < p->target_ms) {
            /* fewer levels only when the frame, scaled by the vertex count
             * of V(h, L-1) / V(h, L), would still meet the target: no
             * oscillation between two level counts */
            s.levels--;
            s.since_change_s = 0;
        }
    }
    return s;
}
