/* SPDX-License-Identifier: MIT
 * The forward-looking sonar (thesis VIII.B: "contact within the sonar
 * acquisition cone"): a fan of beams from the bow, each ray-cast against
 * the obstacles (exactly), the pool's walls and floor (planes) and the sea
 * floor (marched along the beam, then bisected), with seeded Gaussian range
 * noise. The returns are placed in the world by the navigator's estimate
 * and the compass, as the vehicle itself would place them: the replanner
 * reads those, never the truth (docs/autonomy.md, "The sonar"). */
#include "gnc_factors.h"

#include <math.h>
#include <string.h>

#define FLOOR_STEP 4.0   /* m between the march's floor samples along a beam */
#define FLOOR_SECANTS 3  /* regula falsi steps on the crossing step */

static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* A standard normal from the beam's own stream (Box-Muller). */
static double gauss(uint64_t seed, long scan, int beam)
{
    uint64_t st = seed ^ ((uint64_t)scan * 0xD1B54A32D192ED03ull) ^ ((uint64_t)beam << 40);
    const double u1 = ((double)(splitmix(&st) >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (double)(splitmix(&st) >> 11) * 0x1.0p-53;
    return sqrt(-2 * log(u1)) * cos(2 * DYN_PI * u2);
}

/* The floor's depth at (x, y) (sea floor and the pool's), 0 where none. */
static int floor_depth(const dyn_env *env, double x, double y, double *d)
{
    int have = 0;
    double n[3];
    int mat;
    if (env->floor && env->floor(env->floor_ctx, x, y, d, n, &mat))
        have = 1;
    return have;
}

/* The first crossing of the floor along o + t d, t in (0, tmax]. */
static double floor_ray(const dyn_env *env, const double o[3], const double d[3], double tmax,
                        double shallowest)
{
    if (!env->floor)
        return INFINITY;
    if (env->floor_shallowest) {
        /* The beam's own box: the shallowest floor under it. */
        const double x1 = o[0] + tmax * d[0], y1 = o[1] + tmax * d[1];
        const double b = env->floor_shallowest(env->floor_ctx, o[0] < x1 ? o[0] : x1,
                                               o[1] < y1 ? o[1] : y1, o[0] > x1 ? o[0] : x1,
                                               o[1] > y1 ? o[1] : y1);
        if (b > shallowest)
            shallowest = b;
    }
    const double deepest = o[2] + (d[2] > 0 ? tmax * d[2] : 0);
    if (deepest < shallowest)
        return INFINITY; /* the whole beam is above the shallowest floor under it */
    double fd;
    if (floor_depth(env, o[0], o[1], &fd) && o[2] >= fd)
        return 0; /* the transducer is in the floor */
    /* Nothing to find before the beam gets down to the shallowest floor. */
    double t0 = 0;
    if (isfinite(shallowest) && shallowest > o[2] && d[2] > 0)
        t0 = (shallowest - o[2]) / d[2];
    if (t0 >= tmax)
        return INFINITY;
    /* f(t) = depth of the beam - depth of the floor: < 0 in the water. */
    double f0 = floor_depth(env, o[0] + t0 * d[0], o[1] + t0 * d[1], &fd)
                    ? o[2] + t0 * d[2] - fd
                    : -INFINITY;
    if (f0 >= 0)
        return t0;
    for (double t1 = t0 + FLOOR_STEP;; t1 += FLOOR_STEP) {
        if (t1 > tmax)
            t1 = tmax;
        const double f1 = floor_depth(env, o[0] + t1 * d[0], o[1] + t1 * d[1], &fd)
                              ? o[2] + t1 * d[2] - fd
                              : -INFINITY;
        if (f1 >= 0) {
            if (!isfinite(f0))
                return t1;
            /* Regula falsi: the bilinear floor is nearly straight over a
             * step, so a few secants place the crossing within mm. */
            double lo = t0, hi = t1, flo = f0, fhi = f1;
            for (int k = 0; k < FLOOR_SECANTS; k++) {
                const double tm = lo - flo * (hi - lo) / (fhi - flo);
                const double fm = floor_depth(env, o[0] + tm * d[0], o[1] + tm * d[1], &fd)
                                      ? o[2] + tm * d[2] - fd
                                      : -INFINITY;
                if (!isfinite(fm))
                    break;
                if (fm >= 0) {
                    hi = tm;
                    fhi = fm;
                } else {
                    lo = tm;
                    flo = fm;
                }
            }
            return hi - fhi * (hi - lo) / (fhi - flo);
        }
        if (t1 >= tmax)
            return INFINITY;
        t0 = t1;
        f0 = f1;
    }
}

/* The pool's walls and floor seen from inside: planes n . p = h. */
static double pool_ray(const dyn_env *env, const double o[3], const double d[3])
{
    if (!env->pool)
        return INFINITY;
    const double nrm[5][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, -1}};
    const double h[5] = {env->pool_min[0], -env->pool_max[0], env->pool_min[1],
                         -env->pool_max[1], -env->pool_floor};
    double best = INFINITY;
    for (int k = 0; k < 5; k++) {
        const double nd = nrm[k][0] * d[0] + nrm[k][1] * d[1] + nrm[k][2] * d[2];
        if (nd >= 0)
            continue;
        const double no = nrm[k][0] * o[0] + nrm[k][1] * o[1] + nrm[k][2] * o[2];
        double t = (h[k] - no) / nd;
        if (t < 0)
            t = 0;
        if (t < best)
            best = t;
    }
    return best;
}

void gnc_sonar_scan(gnc_sonar *so, const dyn_vehicle *v, const dyn_state *s,
                    const dyn_env *env, const gnc_nav *nav, const gnc_meas *m, uint64_t seed,
                    double t)
{
    const gnc_sonar_config *c = &so->cfg;
    const double bow_x = v->station_x[v->station_count - 1];
    double R[3][3];
    dyn_state_rotation(s, R);
    const double o[3] = {s->pos[0] + R[0][0] * bow_x, s->pos[1] + R[1][0] * bow_x,
                         s->pos[2] + R[2][0] * bow_x};
    /* Where the vehicle believes the transducer is. */
    const double oe[3] = {nav->pos[0] + m->R[0][0] * bow_x, nav->pos[1] + m->R[1][0] * bow_x,
                          m->depth + m->R[2][0] * bow_x};
    double shallowest = -INFINITY;
    if (env->floor && env->floor_shallowest)
        shallowest = env->floor_shallowest(env->floor_ctx, o[0] - c->range, o[1] - c->range,
                                           o[0] + c->range, o[1] + c->range);
    const int nb = c->beams, nr = c->rows;
    so->count = nb * nr;
    so->nearest = -1;
    so->t = t;
    double best = INFINITY;
    for (int row = 0; row < nr; row++) {
        const double el = -c->tilt + (nr > 1 ? c->height * ((double)row / (nr - 1) - 0.5) : 0);
        for (int b = 0; b < nb; b++) {
            const int k = row * nb + b;
            const double az = nb > 1 ? c->width * ((double)b / (nb - 1) - 0.5) : 0;
            const double db[3] = {cos(el) * cos(az), cos(el) * sin(az), -sin(el)};
            double d[3];
            for (int i = 0; i < 3; i++)
                d[i] = R[i][0] * db[0] + R[i][1] * db[1] + R[i][2] * db[2];
            double hit = c->range;
            int src = -2;
            for (int j = 0; j < env->obstacle_count && env->obstacles; j++) {
                const double tj = dyn_obstacle_ray(&env->obstacles[j], o, d, hit);
                if (tj < hit) {
                    hit = tj;
                    src = j;
                }
            }
            const double tp = pool_ray(env, o, d);
            if (tp < hit) {
                hit = tp;
                src = -1;
            }
            const double tf = floor_ray(env, o, d, hit, shallowest);
            if (tf < hit) {
                hit = tf;
                src = -1;
            }
            gnc_sonar_return *r = &so->r[k];
            r->bearing = az;
            r->elevation = el;
            r->source = src;
            r->hit = 0;
            r->range = 0;
            if (src == -2)
                continue;
            double meas = hit + (c->noise + c->noise_frac * hit) * gauss(seed, so->scans, k);
            if (meas < 0)
                meas = 0;
            if (meas > c->range)
                continue; /* the noise carried it out of range: no return */
            r->hit = 1;
            r->range = meas;
            for (int i = 0; i < 3; i++)
                r->point[i] = oe[i] + meas * (m->R[i][0] * db[0] + m->R[i][1] * db[1] +
                                              m->R[i][2] * db[2]);
            if (meas < best) {
                best = meas;
                so->nearest = k;
            }
        }
    }
}
