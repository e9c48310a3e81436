/* SPDX-License-Identifier: MIT
 * Sensing and the navigator: the measurements the autopilot and the
 * navigator get from the true state, and the navigator's own estimate of
 * the position (truth, or dead reckoning from heading and speed through the
 * water plus the current it is told of), with a variance that a fix
 * shrinks. The filters of issue 12 (dvl, tan) are in gnc_navfilter.c. */
#include "gnc.h"

#include <math.h>
#include <string.h>

/* Dead reckoning's error growth: a 1 % of distance run (1 sigma) drift,
 * as a variance per metre: (0.01 d)^2 grows like d^2; kept linear in d
 * (a random walk of 0.1 m^2 per metre) so that the Kalman update stays
 * scalar. Stated in docs/autonomy.md; the dvl and tan filters
 * (gnc_navfilter.c) carry a covariance from the sensors' models instead. */
#define DR_VAR_PER_M 0.1

void gnc_sense(const dyn_state *s, const dyn_env *env, gnc_meas *m)
{
    gnc_sense_known(s, env, NULL, m);
}

void gnc_sense_known(const dyn_state *s, const dyn_env *env, const dyn_floor_sample *known,
                     gnc_meas *m)
{
    memset(m, 0, sizeof *m);
    dyn_state_euler(s, &m->phi, &m->theta, &m->psi);
    memcpy(m->nu, s->nu, sizeof m->nu);
    dyn_state_rotation(s, m->R);
    m->depth = s->pos[2];
    if (!env)
        return;
    double floor = 0;
    int have = 0;
    dyn_floor_sample under;
    if (dyn_floor_under(env, s, known, &under)) {
        floor = under.depth;
        have = 1;
    }
    if (env->pool) {
        const double pf = env->pool_floor;
        if (!have || pf < floor)
            floor = pf;
        have = 1;
    }
    if (have) {
        m->has_altitude = 1;
        m->altitude = floor - s->pos[2];
    }
}

const char *gnc_nav_mode_name(gnc_nav_mode m)
{
    static const char *const names[GNC_NAV_COUNT] = {"dead-reckoning", "truth", "dvl", "tan"};
    return m >= 0 && m < GNC_NAV_COUNT ? names[m] : "?";
}

gnc_nav_mode gnc_nav_mode_find(const char *name)
{
    for (int i = 0; i < GNC_NAV_COUNT; i++)
        if (strcmp(name, gnc_nav_mode_name((gnc_nav_mode)i)) == 0)
            return (gnc_nav_mode)i;
    return GNC_NAV_COUNT;
}

void gnc_nav_init(gnc_nav *n, gnc_nav_mode mode, const double pos[3], const double current[3])
{
    memset(n, 0, sizeof *n);
    n->mode = mode;
    memcpy(n->pos, pos, sizeof n->pos);
    memcpy(n->start, pos, sizeof n->start);
    if (current)
        memcpy(n->current, current, sizeof n->current);
    n->drift_rate = DR_VAR_PER_M;
}

void gnc_nav_predict(gnc_nav *n, const gnc_meas *m, const double truth[3], double dt)
{
    if (n->mode == GNC_NAV_TRUTH) {
        memcpy(n->pos, truth, sizeof n->pos);
        n->var_xy = 0;
        n->started = 1;
        return;
    }
    /* World velocity over the ground as the navigator believes it: the
     * water velocity rotated by the compass attitude, plus the current it
     * knows of; integrated by the trapezoid rule between updates. */
    double vel[3];
    for (int i = 0; i < 3; i++)
        vel[i] = m->R[i][0] * m->nu[0] + m->R[i][1] * m->nu[1] + m->R[i][2] * m->nu[2] +
                 n->current[i];
    if (!n->started) {
        memcpy(n->vel_prev, vel, sizeof vel);
        n->started = 1;
    }
    for (int i = 0; i < 2; i++)
        n->pos[i] += 0.5 * (vel[i] + n->vel_prev[i]) * dt;
    n->pos[2] = m->depth; /* the pressure depth */
    memcpy(n->vel_prev, vel, sizeof vel);
    n->var_xy += n->drift_rate * hypot(vel[0], vel[1]) * dt;
}

void gnc_nav_fix(gnc_nav *n, double x, double y, double sigma)
{
    if (n->mode == GNC_NAV_TRUTH || !(sigma >= 0) || !isfinite(x) || !isfinite(y))
        return;
    const double r = sigma * sigma;
    const double k = n->var_xy + r > 0 ? n->var_xy / (n->var_xy + r) : 1.0;
    n->pos[0] += k * (x - n->pos[0]);
    n->pos[1] += k * (y - n->pos[1]);
    n->var_xy *= 1.0 - k;
}
