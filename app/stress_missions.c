/* SPDX-License-Identifier: MIT
 * auvsim stress --missions: every vehicle flies its own seeded random
 * mission under its own autopilot instead of a random command program, and
 * a new one from where it is whenever one ends, so that autonomous
 * vehicle-hours can be run by the thousand. The missions are mission files
 * (text), parsed by gnc_mission_parse like any other. Internal to app/. */
#include "stress_missions.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

uint64_t stress_rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double stress_rng_uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * ((double)(stress_rng_next(s) >> 11) * 0x1.0p-53);
}

/* A waypoint in the world: the pool's box, the sea within 2 km, a floor
 * where it is 10 to 300 m deep (200 tries, else where the vehicle is). */
static void waypoint(const wld_world *w, uint64_t *rng, double x0, double y0, double *x,
                     double *y, double *floor)
{
    *x = x0;
    *y = y0;
    *floor = -1;
    if (w->kind == WLD_POOL) {
        *x = stress_rng_uniform(rng, -DYN_POOL_LENGTH_M / 2 + 4, DYN_POOL_LENGTH_M / 2 - 4);
        *y = stress_rng_uniform(rng, -DYN_POOL_WIDTH_M / 2 + 3, DYN_POOL_WIDTH_M / 2 - 3);
        *floor = DYN_POOL_DEPTH_M;
        return;
    }
    if (w->kind != WLD_FLOOR) {
        *x = x0 + stress_rng_uniform(rng, -1500, 1500);
        *y = y0 + stress_rng_uniform(rng, -1500, 1500);
        return;
    }
    const ter_grid *g = &w->grid;
    const double ex = (g->rows - 1) * g->dy * 0.45, ey = (g->cols - 1) * g->dx * 0.45;
    for (int tries = 0; tries < 200; tries++) {
        double cx = x0 + stress_rng_uniform(rng, -1500, 1500), cy = y0 + stress_rng_uniform(rng, -1500, 1500), d, n[3];
        int mat;
        if (fabs(cx) < ex && fabs(cy) < ey && wld_floor((void *)w, cx, cy, &d, n, &mat) &&
            d > 10 && d < 300) {
            *x = cx;
            *y = cy;
            *floor = d;
            return;
        }
    }
}

int stress_mission_make(const wld_world *w, const dyn_vehicle *v, uint64_t *rng,
                        const dyn_state *from, double seconds, gnc_mission *m, gnc_error *err)
{
    char text[16384];
    size_t len = 0;
    double phi, th, psi;
    dyn_state_euler(from, &phi, &th, &psi);
    const double umax = 0.9 * v->act_max[DYN_ACT_RPM] * 0.012 * 2 * DYN_PI / 60;
    const int pool = w->kind == WLD_POOL;
    const double speed = pool ? stress_rng_uniform(rng, 0.5, 1.0) : stress_rng_uniform(rng, 0.8, umax);
    len += (size_t)snprintf(text + len, sizeof text - len,
                            "# auvsim mission 1\nname stress\n"
                            "start x=%.17g y=%.17g z=%.17g phi=%.17g theta=%.17g psi=%.17g "
                            "u=%.17g v=%.17g w=%.17g\n"
                            "speed %.3f\nradius %g\nnavigation %s\n",
                            from->pos[0], from->pos[1], from->pos[2], phi / DYN_DEG,
                            th / DYN_DEG, psi / DYN_DEG, from->nu[0], from->nu[1], from->nu[2],
                            speed, pool ? 3.0 : 15.0,
                            stress_rng_next(rng) & 1 ? "truth" : "dead-reckoning");
    if (w->kind == WLD_FLOOR)
        len += (size_t)snprintf(text + len, sizeof text - len, "limits min_altitude=3\n");
    double x = from->pos[0], y = from->pos[1], planned = 0;
    for (int leg = 0; leg < 60 && planned < seconds && len < sizeof text - 200; leg++) {
        double nx, ny, floor;
        waypoint(w, rng, x, y, &nx, &ny, &floor);
        planned += hypot(nx - x, ny - y) / speed + 30;
        x = nx;
        y = ny;
        if (floor > 0 && !pool && (stress_rng_next(rng) & 1))
            len += (size_t)snprintf(text + len, sizeof text - len,
                                    "goto x=%.1f y=%.1f altitude=%.1f\n", x, y,
                                    stress_rng_uniform(rng, 5, 30));
        else {
            const double zmax = pool ? DYN_POOL_DEPTH_M - 0.8 : floor > 0 ? floor - 8 : 200;
            len += (size_t)snprintf(text + len, sizeof text - len, "goto x=%.1f y=%.1f z=%.2f\n",
                                    x, y, stress_rng_uniform(rng, pool ? 0.8 : 2, zmax > 2 ? zmax : 2));
        }
        if ((stress_rng_next(rng) % 8) == 0 && !pool)
            len += (size_t)snprintf(text + len, sizeof text - len, "loiter seconds=%.0f\n",
                                    stress_rng_uniform(rng, 30, 300));
    }
    if (len < sizeof text - 20)
        len += (size_t)snprintf(text + len, sizeof text - len, "surface\n");
    return gnc_mission_parse(text, len, "stress mission", m, err);
}
