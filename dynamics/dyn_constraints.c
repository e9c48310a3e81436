/* SPDX-License-Identifier: MIT
 * Dynamic constraints (thesis V.D, VI.A, VIII.A): the free surface, the NPS
 * pool's walls and floor, and the sea floor with its materials.
 *
 * Everything here is computed once per force evaluation, in
 * dyn_kin_prepare(), and handed to the equations through dyn_kin: the
 * buoyancy of the submerged stations (the hydrostatic part uses it near the
 * surface) and the resultant of the contact forces at their points of
 * application (the constraint part). The equations stay pure and per axis.
 *
 * The model (docs/constraints.md has the derivations and numbers):
 *   - Free surface at z = 0. Each station is an elliptic section of
 *     half-width b/2 and half-height h/2, smeared over its share of the
 *     hull length; its submerged fraction is the circular-segment fraction
 *     of its depth over its vertical half-extent, and the buoyancy acts at
 *     the submerged centroid. Continuous in the state at every attitude.
 *     Fully submerged, the sum is exactly -B along the down axis at the
 *     centre of buoyancy, and the textbook term is used unchanged.
 *   - Contacts: the deepest point of every station section (its support
 *     point towards the obstacle) and six fin tips, against each obstacle:
 *     four pool walls, the pool floor, the sea floor (by callback), and a
 *     ceiling at z = -freeboard. A spring-damper per point whose stiffness
 *     and damping come from the point's effective mass (J M^-1 J^T, added
 *     mass and rotation included), so each material has the same natural
 *     frequency and restitution wherever the hull touches; the points
 *     touching one obstacle share it in proportion to their depths, so a
 *     hull lying along a floor is as stiff as one touching it at a point.
 *     Friction is regularised Coulomb. Silt is soft and overdamped and its
 *     damper also pulls (suction), so a hull sinks in and is held.
 *
 * Determinism: fixed loops in station, fin and obstacle order; no state. */
#include "dyn.h"
#include "dyn_constraints.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define P(name) (v->p[DYN_P_##name])

/* Contact parameters per material: natural frequency (rad/s), damping
 * ratio, friction coefficient, and whether the damper also pulls. The
 * force is clamped at zero (a floor does not pull) except in silt, so the
 * restitution is higher than the unclamped exp(-zeta pi / sqrt(1-zeta^2));
 * docs/constraints.md gives the measured values. */
typedef struct mat_params {
    double omega, zeta, mu;
    int suction;
} mat_params;

static const mat_params mat_table[DYN_MAT_COUNT] = {
    [DYN_MAT_SAND] = {8.0, 1.0, 0.5, 0},       /* restitution ~0.1 (measured, docs) */
    [DYN_MAT_ROCK] = {12.0, 0.5, 0.6, 0},      /* ~0.3 */
    [DYN_MAT_SILT] = {3.0, 1.5, 0.9, 1},       /* overdamped and pulling: 0, holds */
    [DYN_MAT_CONCRETE] = {12.0, 0.55, 0.5, 0}, /* ~0.3 */
    [DYN_MAT_SURFACE] = {12.0, 1.0, 0.0, 0},   /* critically damped, frictionless */
};

#define SILT_SPRING_BACK 0.1 /* silt's spring when not being entered */
#define RAMP_DEPTH 0.005    /* m: the damper fades in over the first 5 mm */
#define SLIP_SPEED 0.02     /* m/s: friction is viscous below this */
#define FRICTION_RATE 10.0  /* 1/s: most friction damping per unit effective mass */
/* Silt holds a hull by cohesion, not only by friction: its undrained shear
 * strength acts over the embedded area (soft marine silt at the sea bed:
 * 1 to 5 kPa; 2 kPa here), so the tangential limit of a station in silt is
 * mu |F_n| + SILT_COHESION * (chord of the embedded section) * (its share of
 * the hull length). */
#define SILT_COHESION 2000.0 /* Pa */
#define SILT_SLIP_SPEED 0.005 /* m/s: silt's friction is viscous below this */

const char *dyn_material_name(dyn_material m)
{
    static const char *const n[] = {"sand", "rock", "silt", "concrete", "surface"};
    return m >= 0 && m < DYN_MAT_COUNT ? n[m] : "?";
}

const char *dyn_feature_name(dyn_feature f)
{
    static const char *const n[] = {"south wall", "north wall", "west wall", "east wall",
                                    "pool floor", "sea floor", "surface", "obstacle"};
    return f >= 0 && f < DYN_FEAT_COUNT ? n[f] : "?";
}

void dyn_env_world(dyn_env *env, const dyn_vehicle *v, int surface, int pool,
                   dyn_floor_fn *floor, void *floor_ctx)
{
    memset(env, 0, sizeof *env);
    env->surface = surface;
    env->freeboard = v ? dyn_vehicle_freeboard(v) : 0;
    env->pool = pool;
    if (pool) {
        env->pool_min[0] = -DYN_POOL_LENGTH_M / 2;
        env->pool_max[0] = DYN_POOL_LENGTH_M / 2;
        env->pool_min[1] = -DYN_POOL_WIDTH_M / 2;
        env->pool_max[1] = DYN_POOL_WIDTH_M / 2;
        env->pool_floor = DYN_POOL_DEPTH_M;
    }
    env->floor = floor;
    env->floor_ctx = floor_ctx;
}

int dyn_env_constrained(const dyn_env *env)
{
    return env && (env->surface || env->pool || env->floor ||
                   (env->obstacles && env->obstacle_count > 0));
}

double dyn_env_max_dt(const dyn_env *env, int integrator)
{
    if (!dyn_env_constrained(env))
        return 1.0;
    return integrator == DYN_EULER ? 0.02 : 0.1;
}

/* ---- geometry ------------------------------------------------------------ */

void dyn_fin_points(const dyn_vehicle *v, double pts[DYN_FIN_POINTS][3])
{
    const int n = v->station_count;
    const int aft = 0, bow = n > 2 ? n - 2 : n - 1;
    const double ra_y = 1.5 * v->station_b[aft] / 2, ra_z = 1.5 * v->station_h[aft] / 2;
    const double rb_y = 1.5 * v->station_b[bow] / 2;
    const double xa = v->station_x[aft], xb = v->station_x[bow];
    const double p[DYN_FIN_POINTS][3] = {
        {xa, 0, -ra_z}, {xa, 0, ra_z}, {xa, -ra_y, 0}, {xa, ra_y, 0}, /* rudders, stern planes */
        {xb, -rb_y, 0}, {xb, rb_y, 0},                                /* bow planes */
    };
    memcpy(pts, p, sizeof p);
}

/* Share of the hull length that station i stands for (trapezoid weights). */
static double station_len(const dyn_vehicle *v, int i)
{
    const int n = v->station_count;
    const double lo = i > 0 ? v->station_x[i - 1] : v->station_x[i];
    const double hi = i < n - 1 ? v->station_x[i + 1] : v->station_x[i];
    return (hi - lo) / 2;
}

/* Support point of station i's section (body frame) in the body direction u
 * (unit): the point of the ellipse x = x_i, (y/(b/2))^2 + (z/(h/2))^2 <= 1
 * furthest along u. Writes it and returns u . point. */
static double section_support(const dyn_vehicle *v, int i, const double u[3], double out[3])
{
    const double ay = v->station_b[i] / 2, az = v->station_h[i] / 2;
    const double sy = ay * u[1], sz = az * u[2];
    const double den = sqrt(sy * sy + sz * sz);
    out[0] = v->station_x[i];
    out[1] = den > 1e-12 ? ay * sy / den : 0;
    out[2] = den > 1e-12 ? az * sz / den : 0;
    return u[0] * out[0] + den;
}

static void rot_t(double R[3][3], const double w[3], double b[3])
{
    for (int i = 0; i < 3; i++)
        b[i] = R[0][i] * w[0] + R[1][i] * w[1] + R[2][i] * w[2];
}

static void rot(double R[3][3], const double b[3], double w[3])
{
    for (int i = 0; i < 3; i++)
        w[i] = R[i][0] * b[0] + R[i][1] * b[1] + R[i][2] * b[2];
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* ---- buoyancy -------------------------------------------------------------- */

/* Submerged fraction of a unit disk whose centre is at normalised depth t
 * (the surface cuts it at s = -t, s positive down), and the centroid of
 * the submerged part along s. */
static void segment(double t, double *frac, double *centroid)
{
    if (t >= 1) {
        *frac = 1;
        *centroid = 0;
        return;
    }
    if (t <= -1) {
        *frac = 0;
        *centroid = 0;
        return;
    }
    const double r = sqrt(1 - t * t);
    const double area = acos(-t) + t * r; /* pi * fraction */
    *frac = area / DYN_PI;
    *centroid = area > 1e-300 ? (2.0 / 3.0) * r * r * r / area : 1;
}

/* Vertical half-extent of station i with the world down axis d (body): the
 * section's, with the station's share of the length added in quadrature so
 * that it is never zero (a vehicle standing on its nose still crosses the
 * surface smoothly). */
static double station_half_extent(const dyn_vehicle *v, int i, const double d[3],
                                  double *ay2, double *az2, double *ax2)
{
    const double ay = v->station_b[i] / 2, az = v->station_h[i] / 2;
    const double ax = station_len(v, i) / 2;
    *ay2 = ay * ay;
    *az2 = az * az;
    *ax2 = ax * ax;
    return sqrt(*ax2 * d[0] * d[0] + *ay2 * d[1] * d[1] + *az2 * d[2] * d[2]);
}

/* Returns 1 when some station reaches the surface (the per-station sum is
 * then needed), else 0 with nothing written. */
static int buoyancy(const dyn_vehicle *v, const dyn_state *s, double R[3][3], int force_all,
                    double F[3], double Mo[3], double *fraction)
{
    const double d[3] = {R[2][0], R[2][1], R[2][2]}; /* world down in body axes */
    const int n = v->station_count;
    if (!force_all) {
        /* Broad phase: cz - hz >= z - |x_i| - sqrt(ax^2 + ay^2 + az^2), so a
         * vehicle deeper than that bound reaches the surface nowhere (what
         * the loop below would find, without its square roots). */
        double xmax = 0, e2 = 0;
        for (int i = 0; i < n; i++) {
            const double ay = v->station_b[i] / 2, az = v->station_h[i] / 2;
            const double ax = station_len(v, i) / 2;
            const double q = ax * ax + ay * ay + az * az;
            e2 = q > e2 ? q : e2;
            xmax = fabs(v->station_x[i]) > xmax ? fabs(v->station_x[i]) : xmax;
        }
        if (s->pos[2] > xmax + sqrt(e2) + 1e-6)
            return 0;
        int reaches = 0;
        for (int i = 0; i < n && !reaches; i++) {
            double ay2, az2, ax2;
            const double hz = station_half_extent(v, i, d, &ay2, &az2, &ax2);
            const double cz = s->pos[2] + R[2][0] * v->station_x[i];
            reaches = cz - hz < 0;
        }
        if (!reaches)
            return 0;
    }
    double wsum = 0, xsum = 0;
    for (int i = 0; i < n; i++) {
        const double w = DYN_PI * v->station_b[i] * v->station_h[i] / 4 * station_len(v, i);
        wsum += w;
        xsum += w * v->station_x[i];
    }
    const double xbar = xsum / wsum;
    const double B = P(B);
    double fs = 0;
    F[0] = F[1] = F[2] = 0;
    Mo[0] = Mo[1] = Mo[2] = 0;
    for (int i = 0; i < n; i++) {
        double ay2, az2, ax2;
        const double hz = station_half_extent(v, i, d, &ay2, &az2, &ax2);
        const double x = v->station_x[i];
        const double cz = s->pos[2] + R[2][0] * x;
        double f, sbar;
        segment(cz / hz, &f, &sbar);
        if (f <= 0)
            continue;
        const double w = DYN_PI * v->station_b[i] * v->station_h[i] / 4 * station_len(v, i);
        const double Bi = B * (w * f / wsum);
        fs += w * f;
        const double fi[3] = {-Bi * d[0], -Bi * d[1], -Bi * d[2]};
        const double r[3] = {P(xB) + (x - xbar) + sbar * ax2 * d[0] / hz,
                             P(yB) + sbar * ay2 * d[1] / hz, P(zB) + sbar * az2 * d[2] / hz};
        double m[3];
        cross(r, fi, m);
        for (int k = 0; k < 3; k++) {
            F[k] += fi[k];
            Mo[k] += m[k];
        }
    }
    if (fraction)
        *fraction = fs / wsum;
    return 1;
}

void dyn_buoyancy_stations(const dyn_vehicle *v, const dyn_state *s, double force[3],
                           double moment[3], double *fraction)
{
    double R[3][3];
    dyn_state_rotation(s, R);
    buoyancy(v, s, R, 1, force, moment, fraction);
}

/* Submerged fraction, level, body origin at depth z0. */
static double level_fraction(const dyn_vehicle *v, double z0)
{
    dyn_state s = dyn_state_zero();
    s.pos[2] = z0;
    double F[3], M[3], f;
    dyn_buoyancy_stations(v, &s, F, M, &f);
    return f;
}

double dyn_vehicle_freeboard(const dyn_vehicle *v)
{
    const double want = P(W) / P(B);
    double top = 0, hmax = 0;
    for (int i = 0; i < v->station_count; i++) {
        if (v->station_h[i] / 2 > hmax)
            hmax = v->station_h[i] / 2;
    }
    double fins[DYN_FIN_POINTS][3];
    dyn_fin_points(v, fins);
    for (int k = 0; k < DYN_FIN_POINTS; k++)
        if (-fins[k][2] > top)
            top = -fins[k][2];
    if (hmax > top)
        top = hmax;
    /* The level draft where the submerged fraction is W/B (bisection on a
     * monotone function); a vehicle at least as heavy as its buoyancy
     * floats (at best) awash, its hull top at the surface. */
    double lo = -hmax, hi = hmax;
    if (want >= 1) {
        lo = hi;
    } else {
        for (int it = 0; it < 100; it++) {
            const double mid = (lo + hi) / 2;
            if (level_fraction(v, mid) < want)
                lo = mid;
            else
                hi = mid;
        }
    }
    const double fb = top - lo; /* highest part above the water */
    return fb > 0 ? fb : 0;
}

/* ---- contacts ------------------------------------------------------------ */

/* One candidate point against one obstacle (dyn_constraints.h). */
typedef dyn_cand cand;

/* Room for the most points one obstacle gives (the obstacles' gather has
 * half-station points too). */
#define MAX_POINTS DYN_OBSTACLE_POINTS

/* ---- broad phase ---------------------------------------------------------
 * Skips only work that cannot produce a contact, so that the contacts are
 * bit-identical to testing every point (docs/constraints.md, "Broad phase").
 * Every contact point lies within `radius` of the body origin: a station's
 * support point is on its section ellipse at x_i (|p| <= sqrt(x_i^2 +
 * max(b, h)^2 / 4)), a fin tip is a fixed point. BROAD_MARGIN covers the
 * rounding of the narrow phase's own arithmetic (~1e-12 m here) many times
 * over and is far below anything physical. */
#define BROAD_MARGIN 1e-6 /* m */

static double reach_radius(const dyn_vehicle *v, double fins[DYN_FIN_POINTS][3])
{
    double r2 = 0;
    for (int i = 0; i < v->station_count; i++) {
        const double a = v->station_b[i] > v->station_h[i] ? v->station_b[i] : v->station_h[i];
        const double q = v->station_x[i] * v->station_x[i] + a * a / 4;
        r2 = q > r2 ? q : r2;
    }
    for (int k = 0; k < DYN_FIN_POINTS; k++) {
        const double q = fins[k][0] * fins[k][0] + fins[k][1] * fins[k][1] + fins[k][2] * fins[k][2];
        r2 = q > r2 ? q : r2;
    }
    return sqrt(r2) + BROAD_MARGIN;
}

/* How far along the body direction ub (unit) point i (station or fin tip)
 * can reach from the body origin: a station's section point (x_i, y, z),
 * (y/ay)^2 + (z/az)^2 <= 1, reaches at most ub0 x_i + max(ay, az) sxy along
 * ub, sxy = sqrt(ub1^2 + ub2^2); a fin tip exactly ub . tip. */
static double point_reach(const dyn_vehicle *v, double fins[DYN_FIN_POINTS][3],
                          const double ub[3], double sxy, int i)
{
    const int n = v->station_count;
    if (i < n) {
        const double a = v->station_b[i] > v->station_h[i] ? v->station_b[i] : v->station_h[i];
        return ub[0] * v->station_x[i] + a / 2 * sxy + BROAD_MARGIN;
    }
    const double *f = fins[i - n];
    return ub[0] * f[0] + ub[1] * f[1] + ub[2] * f[2] + BROAD_MARGIN;
}

/* Every point of the vehicle that is inside obstacle `feat`: the stations'
 * support points towards it and the fin tips. Returns the count. */
static int gather(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                  double R[3][3], dyn_feature feat, cand *out)
{
    if ((int)feat >= DYN_FEAT_OBSTACLE) /* obstacles: dyn_obstacles.c */
        return dyn_obstacle_gather(v, s, &env->obstacles[feat - DYN_FEAT_OBSTACLE], R, out);
    const int n = v->station_count;
    double fins[DYN_FIN_POINTS][3];
    dyn_fin_points(v, fins);
    const double radius = reach_radius(v, fins);
    int count = 0;
    if (feat == DYN_FEAT_FLOOR) {
        /* Broad phase: the shallowest floor within the vehicle's reach in
         * x and y; a point that cannot get below it is not queried. */
        double shallowest = -INFINITY, sxy = 0;
        if (env->floor_shallowest) {
            shallowest = env->floor_shallowest(env->floor_ctx, s->pos[0] - radius,
                                               s->pos[1] - radius, s->pos[0] + radius,
                                               s->pos[1] + radius);
            if (s->pos[2] + radius < shallowest)
                return 0;
            sxy = sqrt(R[2][1] * R[2][1] + R[2][2] * R[2][2]);
        }
        const double down_b[3] = {R[2][0], R[2][1], R[2][2]}; /* world down in body axes */
        for (int i = 0; i < n + DYN_FIN_POINTS; i++) {
            double rb[3];
            double depth, nrm[3];
            int mat = DYN_MAT_SAND;
            if (shallowest > -INFINITY &&
                s->pos[2] + point_reach(v, fins, down_b, sxy, i) < shallowest)
                continue;
            if (i < n) {
                /* The section's deepest point along the floor normal under
                 * its centre. */
                const double cb[3] = {v->station_x[i], 0, 0};
                double cw[3];
                rot(R, cb, cw);
                if (!env->floor(env->floor_ctx, s->pos[0] + cw[0], s->pos[1] + cw[1], &depth,
                                nrm, &mat))
                    continue;
                const double down[3] = {-nrm[0], -nrm[1], -nrm[2]};
                double ub[3];
                rot_t(R, down, ub);
                section_support(v, i, ub, rb);
            } else {
                memcpy(rb, fins[i - n], sizeof rb);
            }
            double pw[3];
            rot(R, rb, pw);
            for (int k = 0; k < 3; k++)
                pw[k] += s->pos[k];
            if (!env->floor(env->floor_ctx, pw[0], pw[1], &depth, nrm, &mat))
                continue;
            const double pen = (pw[2] - depth) * -nrm[2];
            if (!(pen > 0))
                continue;
            cand *c = &out[count++];
            memcpy(c->pw, pw, sizeof pw);
            memcpy(c->rb, rb, sizeof rb);
            memcpy(c->n, nrm, sizeof nrm);
            c->depth = pen;
            c->material = mat >= 0 && mat < DYN_MAT_SURFACE ? mat : DYN_MAT_SAND;
            c->point = i < n ? i : DYN_MAX_STATIONS + (i - n);
        }
        return count;
    }
    /* Planes: interior n . p >= h. */
    double nw[3] = {0, 0, 0}, h = 0;
    int mat = DYN_MAT_CONCRETE;
    switch (feat) {
    case DYN_FEAT_WALL_SOUTH: nw[0] = 1; h = env->pool_min[0]; break;
    case DYN_FEAT_WALL_NORTH: nw[0] = -1; h = -env->pool_max[0]; break;
    case DYN_FEAT_WALL_WEST: nw[1] = 1; h = env->pool_min[1]; break;
    case DYN_FEAT_WALL_EAST: nw[1] = -1; h = -env->pool_max[1]; break;
    case DYN_FEAT_POOL_FLOOR: nw[2] = -1; h = -env->pool_floor; break;
    case DYN_FEAT_SURFACE: nw[2] = 1; h = -env->freeboard; mat = DYN_MAT_SURFACE; break;
    default: return 0;
    }
    const double np = nw[0] * s->pos[0] + nw[1] * s->pos[1] + nw[2] * s->pos[2];
    /* Broad phase: no point reaches further than `radius` from the origin
     * (or, tighter, than its reach into the wall). */
    if (h - np + radius < 0)
        return 0;
    const double into[3] = {-nw[0], -nw[1], -nw[2]};
    double ub[3];
    rot_t(R, into, ub);
    {
        const double sxy = sqrt(ub[1] * ub[1] + ub[2] * ub[2]);
        double most = -INFINITY;
        for (int i = 0; i < n + DYN_FIN_POINTS; i++) {
            const double r = point_reach(v, fins, ub, sxy, i);
            most = r > most ? r : most;
        }
        if (h - np + most < 0)
            return 0;
    }
    for (int i = 0; i < n + DYN_FIN_POINTS; i++) {
        double rb[3], pw[3];
        if (i < n)
            section_support(v, i, ub, rb);
        else
            memcpy(rb, fins[i - n], sizeof rb);
        rot(R, rb, pw);
        const double pen = h - (np + nw[0] * pw[0] + nw[1] * pw[1] + nw[2] * pw[2]);
        if (!(pen > 0))
            continue;
        cand *c = &out[count++];
        for (int k = 0; k < 3; k++)
            c->pw[k] = pw[k] + s->pos[k];
        memcpy(c->rb, rb, sizeof rb);
        memcpy(c->n, nw, sizeof nw);
        c->depth = pen;
        c->material = mat;
        c->point = i < n ? i : DYN_MAX_STATIONS + (i - n);
    }
    return count;
}

static int feature_on(const dyn_env *env, int f)
{
    if (f >= DYN_FEAT_OBSTACLE)
        return f < dyn_contact_slots(env);
    if (f <= DYN_FEAT_POOL_FLOOR)
        return env->pool;
    if (f == DYN_FEAT_FLOOR)
        return env->floor != NULL;
    return env->surface;
}

/* 1 / (J M^-1 J^T) for a generalised direction J (body force, moment). */
static double jacobian_mass(const dyn_vehicle *v, const double J[6])
{
    double q = 0;
    for (int i = 0; i < 6; i++) {
        double acc = 0;
        for (int j = 0; j < 6; j++)
            acc += v->mass_inverse[i][j] * J[j];
        q += J[i] * acc;
    }
    return q > 0 ? 1 / q : 0;
}

/* The same for a unit body force along nb at body point rb. */
static double effective_mass(const dyn_vehicle *v, const double rb[3], const double nb[3])
{
    double J[6];
    J[0] = nb[0];
    J[1] = nb[1];
    J[2] = nb[2];
    cross(rb, nb, J + 3);
    return jacobian_mass(v, J);
}

static void keep_contact(dyn_contact_set *set, const dyn_contact *c)
{
    int pos = set->kept;
    while (pos > 0 && set->c[pos - 1].depth < c->depth)
        pos--;
    if (pos >= DYN_KIN_CONTACTS)
        return;
    int last = set->kept < DYN_KIN_CONTACTS ? set->kept : DYN_KIN_CONTACTS - 1;
    for (int j = last; j > pos; j--)
        set->c[j] = set->c[j - 1];
    set->c[pos] = *c;
    if (set->kept < DYN_KIN_CONTACTS)
        set->kept++;
}

/* Contact forces: resultant force and moment in body axes, and the set. */
static void contacts(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                     double R[3][3], double F[3], double Mo[3], dyn_contact_set *set)
{
    static _Thread_local cand buf[MAX_POINTS];
    memset(set, 0, sizeof *set);
    F[0] = F[1] = F[2] = Mo[0] = Mo[1] = Mo[2] = 0;
    for (int feat = 0; feat < dyn_contact_slots(env); feat++) {
        if (!feature_on(env, feat))
            continue;
        int n = gather(v, s, env, R, (dyn_feature)feat, buf);
        /* Fins cut into silt: a thin plate edge-on has next to no bearing
         * in it (N_c s_u over its thickness), so in silt only the hull's
         * sections bear and hold; the fin tips sink in with the hull
         * (the stress test still measures them). */
        int kept_n = 0;
        for (int j = 0; j < n; j++)
            if (!(buf[j].material == DYN_MAT_SILT && buf[j].point >= DYN_MAX_STATIONS))
                buf[kept_n++] = buf[j];
        n = kept_n;
        if (n == 0)
            continue;
        double dsum = 0;
        for (int j = 0; j < n; j++)
            dsum += buf[j].depth;
        /* The effective mass of the pattern: the depth-weighted mean of the
         * points' Jacobians J = [n, r x n] (body), so a hull lying along a
         * floor has its whole heave mass and a nose touching a wall only
         * what the nose carries. */
        double Jf[6] = {0, 0, 0, 0, 0, 0};
        for (int j = 0; j < n; j++) {
            double nb[3], rn[3];
            rot_t(R, buf[j].n, nb);
            cross(buf[j].rb, nb, rn);
            const double w = buf[j].depth / dsum;
            for (int k = 0; k < 3; k++) {
                Jf[k] += w * nb[k];
                Jf[3 + k] += w * rn[k];
            }
        }
        const double me = jacobian_mass(v, Jf);
        set->features |= 1u << (feat < DYN_FEAT_OBSTACLE ? feat : DYN_FEAT_OBSTACLE);
        set->count += n;
        for (int j = 0; j < n; j++) {
            const cand *c = &buf[j];
            const mat_params *mp = &mat_table[c->material];
            /* Velocity of the point in the world: R (v + omega x r) + current. */
            double om_r[3], vb[3], vw[3];
            cross(s->nu + 3, c->rb, om_r);
            for (int k = 0; k < 3; k++)
                vb[k] = s->nu[k] + om_r[k];
            rot(R, vb, vw);
            for (int k = 0; k < 3; k++)
                vw[k] += env->current[k];
            const double vn = vw[0] * c->n[0] + vw[1] * c->n[1] + vw[2] * c->n[2];
            const double share = c->depth / dsum;
            const double ramp = c->depth < RAMP_DEPTH ? c->depth / RAMP_DEPTH : 1;
            /* Silt is plastic: it resists being entered with its full
             * spring but springs back with a tenth of it, so what sinks in
             * stays in. */
            const double kspring = mp->suction && vn >= 0 ? SILT_SPRING_BACK : 1;
            double fn = share * me *
                        (kspring * mp->omega * mp->omega * c->depth -
                         2 * mp->zeta * mp->omega * vn * ramp);
            if (!mp->suction && fn < 0)
                fn = 0;
            double fw[3] = {fn * c->n[0], fn * c->n[1], fn * c->n[2]};
            /* Regularised Coulomb friction against the sliding velocity. */
            double vt[3] = {vw[0] - vn * c->n[0], vw[1] - vn * c->n[1], vw[2] - vn * c->n[2]};
            const double st = sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
            if (mp->mu > 0 && st > 1e-12) {
                const double tw[3] = {vt[0] / st, vt[1] / st, vt[2] / st};
                double tb[3];
                rot_t(R, tw, tb);
                const double mt = effective_mass(v, c->rb, tb);
                double cap = mp->mu * fabs(fn);
                if (c->material == DYN_MAT_SILT && c->point < v->station_count) {
                    /* Embedded chord of the section (radius the mean of
                     * its half-axes) times the station's length share. */
                    const int i = c->point;
                    const double r = (v->station_b[i] + v->station_h[i]) / 4;
                    const double d = c->depth < r ? c->depth : r;
                    cap += SILT_COHESION * 2 * sqrt(d * (2 * r - d)) * station_len(v, i);
                }
                /* Silt's viscous zone is narrower (it grips), still
                 * within the damping rate bound below. */
                double slip = c->material == DYN_MAT_SILT ? SILT_SLIP_SPEED : SLIP_SPEED;
                if (mt > 0 && cap / (mt * FRICTION_RATE) > slip)
                    slip = cap / (mt * FRICTION_RATE);
                const double ft = cap * (st < slip ? st / slip : 1);
                for (int k = 0; k < 3; k++)
                    fw[k] -= ft * tw[k];
            }
            double fb[3], mb[3];
            rot_t(R, fw, fb);
            cross(c->rb, fb, mb);
            for (int k = 0; k < 3; k++) {
                F[k] += fb[k];
                Mo[k] += mb[k];
            }
            dyn_contact rec;
            memcpy(rec.point, c->pw, sizeof rec.point);
            memcpy(rec.normal, c->n, sizeof rec.normal);
            rec.depth = c->depth;
            rec.speed = -vn;
            rec.force = fn;
            rec.material = c->material;
            rec.feature = feat < DYN_FEAT_OBSTACLE ? feat : DYN_FEAT_OBSTACLE;
            rec.obstacle = feat < DYN_FEAT_OBSTACLE ? -1 : feat - DYN_FEAT_OBSTACLE;
            rec.body_point = c->point;
            keep_contact(set, &rec);
        }
    }
}

void dyn_constraints_prepare(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                             dyn_kin *k)
{
    k->surface_active = 0;
    for (int i = 0; i < 3; i++)
        k->buoy_f[i] = k->buoy_m[i] = k->contact_f[i] = k->contact_m[i] = 0;
    k->contacts.count = 0;
    k->contacts.features = 0;
    k->contacts.kept = 0;
    if (!dyn_env_constrained(env))
        return;
    /* Astern propulsion (docs/constraints.md, "Astern"): the textbook surge
     * term r2 u^2 Cd0 (eta|eta| - 1) is Healey and Lienard's for u > 0;
     * for u < 0 it reverses the thrust of a forward-turning propeller and
     * turns the hull's drag into a push astern (u' ~ -u^2: a finite-time
     * blow-up). Bounded worlds drive vehicles astern (rpm reversals, a hull
     * backing off a wall or held by silt), so there the term is taken as
     * r2 u|u| Cd0 (eta|eta| - 1): thrust follows the propeller, drag opposes
     * the motion. Identical for u >= 0; the open world keeps the textbook. */
    if (s->nu[0] < 0)
        k->xprop = -k->xprop;
    /* The same for the damping terms linear in u (Zw u w, Muq u q, Yv u v,
     * Nr u r, ...): fitted for forward motion, their sign flips astern and
     * they feed the motion instead of damping it (a vehicle backing at
     * -0.1 m/s under forward thrust reached -6 m/s in 4 s in the bay's
     * stress test). Bounded worlds evaluate them with |u|; identical for
     * u >= 0; the open world keeps the textbook. */
    k->u_lin = fabs(s->nu[0]);
    double R[3][3];
    dyn_state_rotation(s, R);
    if (env->surface)
        k->surface_active = buoyancy(v, s, R, 0, k->buoy_f, k->buoy_m, NULL);
    contacts(v, s, env, R, k->contact_f, k->contact_m, &k->contacts);
}

int dyn_contacts_find(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                      dyn_contact_set *out)
{
    memset(out, 0, sizeof *out);
    if (!dyn_env_constrained(env))
        return 0;
    double R[3][3], F[3], M[3];
    dyn_state_rotation(s, R);
    contacts(v, s, env, R, F, M, out);
    return out->count;
}

void dyn_vehicle_extent(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                        dyn_extent *out)
{
    static _Thread_local cand buf[MAX_POINTS];
    double R[3][3];
    dyn_state_rotation(s, R);
    double fins[DYN_FIN_POINTS][3];
    dyn_fin_points(v, fins);
    out->z_top = INFINITY;
    out->z_bottom = -INFINITY;
    out->beyond_wall = 0;
    out->below_floor = 0;
    out->floor_material = -1;
    const double up[3] = {0, 0, -1}, down[3] = {0, 0, 1};
    double ub[3], db[3];
    rot_t(R, up, ub);
    rot_t(R, down, db);
    for (int i = 0; i < v->station_count + DYN_FIN_POINTS; i++) {
        double pt[3], pb[3], wt[3], wb[3];
        if (i < v->station_count) {
            section_support(v, i, ub, pt);
            section_support(v, i, db, pb);
        } else {
            memcpy(pt, fins[i - v->station_count], sizeof pt);
            memcpy(pb, pt, sizeof pb);
        }
        rot(R, pt, wt);
        rot(R, pb, wb);
        if (s->pos[2] + wt[2] < out->z_top)
            out->z_top = s->pos[2] + wt[2];
        if (s->pos[2] + wb[2] > out->z_bottom)
            out->z_bottom = s->pos[2] + wb[2];
    }
    if (!env)
        return;
    for (int feat = 0; feat < DYN_FEAT_SURFACE; feat++) {
        if (!feature_on(env, feat))
            continue;
        const int n = gather(v, s, env, R, (dyn_feature)feat, buf);
        for (int j = 0; j < n; j++) {
            if (feat <= DYN_FEAT_WALL_EAST) {
                if (buf[j].depth > out->beyond_wall)
                    out->beyond_wall = buf[j].depth;
            } else if (buf[j].depth > out->below_floor) {
                out->below_floor = buf[j].depth;
                out->floor_material = buf[j].material;
            }
        }
    }
}

/* ---- the contact solver: position correction and impulses ---------------
 *
 * Hard contacts (docs/constraints.md, "Hard contacts"). The spring-dampers
 * above are the contact model within a step; they cannot be stiff enough to
 * stop a hull at its top speed within 2 cm and stay stable at the accepted
 * steps (that needs omega ~ 60 rad/s, omega dt = 6 at 0.1 s). So after every
 * step a velocity-level solver with position correction runs on the
 * pattern of each obstacle a point is past by more than its slop:
 *   - position: the body is moved back along the obstacle's normal until
 *     its deepest point is at the slop (exact for a plane; the sea floor
 *     converges in a few iterations);
 *   - velocity: an impulse along the pattern's depth-weighted Jacobian
 *     J = [n, r x n] (the springs' own) turns its approach speed a < 0 into
 *     e |a| away from the obstacle (Newton restitution, e per material);
 *     in the mass metric that changes the kinetic energy by
 *     m_e (e^2 - 1) a^2 / 2 <= 0;
 *   - friction: a Coulomb impulse at the pattern's mean point against its
 *     sliding velocity, at most mu times the normal impulse and at most what
 *     stops the sliding, so it too only removes energy.
 * A pattern that is already moving out keeps at most the speed out it had
 * at the step's start, or e times its approach then (its speed comes from
 * the spring it has just been taken out of). Silt keeps its compliant model (it is
 * made to let the hull in) with the old inelastic backstop at 0.40 m, and
 * the ceiling its backstop at 0.03 m. Each slop is within the stress test's
 * 5 cm (docs: the table of figures from tapes). */
typedef struct solve_params {
    double slop;        /* m past the obstacle the solver lets a point be */
    double restitution; /* Newton's e of the impulse, 0 for none (inelastic) */
    int pattern;        /* 1: the solver above; 0: the single-point backstop */
} solve_params;

static const solve_params solve_table[DYN_MAT_COUNT] = {
    [DYN_MAT_SAND] = {0.02, 0.52, 1},     /* the body rebounds at ~0.24 (docs) */
    [DYN_MAT_ROCK] = {0.01, 0.66, 1},     /* ~0.45 */
    [DYN_MAT_SILT] = {0.40, 0.0, 0},
    [DYN_MAT_CONCRETE] = {0.01, 0.62, 1}, /* ~0.4 */
    [DYN_MAT_SURFACE] = {0.03, 0.0, 0},
};
#define PROJ_ITERATIONS 8

static void apply_impulse(const dyn_vehicle *v, dyn_state *s, const double J[6], double lambda)
{
    for (int i = 0; i < 6; i++) {
        double acc = 0;
        for (int j = 0; j < 6; j++)
            acc += v->mass_inverse[i][j] * J[j];
        s->nu[i] += acc * lambda;
    }
}

/* World velocity of body point rb (current included). */
static void point_velocity(const dyn_state *s, const dyn_env *env, double R[3][3],
                           const double rb[3], double vw[3])
{
    double om_r[3], vb[3];
    cross(s->nu + 3, rb, om_r);
    for (int k = 0; k < 3; k++)
        vb[k] = s->nu[k] + om_r[k];
    rot(R, vb, vw);
    for (int k = 0; k < 3; k++)
        vw[k] += env->current[k];
}

/* Apply to the body velocity the impulse at body point rb along the body
 * unit normal nb that cancels the point's normal velocity vn: fully
 * inelastic, so it only removes kinetic energy. */
static void normal_impulse(const dyn_vehicle *v, dyn_state *s, const double rb[3],
                           const double nb[3], double vn)
{
    double J[6];
    J[0] = nb[0];
    J[1] = nb[1];
    J[2] = nb[2];
    cross(rb, nb, J + 3);
    const double me = jacobian_mass(v, J);
    if (!(me > 0))
        return;
    apply_impulse(v, s, J, -vn * me);
}

/* The impulses of a hard pattern: the points of feature `feat` in buf[0..n)
 * (the state already moved back). */
static void pattern_impulse(const dyn_vehicle *v, const dyn_env *env, const dyn_state *s0,
                            dyn_state *s, double R[3][3], const cand *buf, int n, double e,
                            double mu)
{
    double dsum = 0;
    for (int j = 0; j < n; j++)
        dsum += buf[j].depth;
    if (!(dsum > 0))
        return;
    double J[6] = {0, 0, 0, 0, 0, 0}, nw[3] = {0, 0, 0}, rbar[3] = {0, 0, 0};
    for (int j = 0; j < n; j++) {
        double nb[3], rn[3];
        rot_t(R, buf[j].n, nb);
        cross(buf[j].rb, nb, rn);
        const double w = buf[j].depth / dsum;
        for (int k = 0; k < 3; k++) {
            J[k] += w * nb[k];
            J[3 + k] += w * rn[k];
            nw[k] += w * buf[j].n[k];
            rbar[k] += w * buf[j].rb[k];
        }
    }
    const double me = jacobian_mass(v, J);
    if (!(me > 0))
        return;
    double a = nw[0] * env->current[0] + nw[1] * env->current[1] + nw[2] * env->current[2];
    for (int k = 0; k < 6; k++)
        a += J[k] * s->nu[k];
    /* The target normal speed b. The approach speed is the pattern's at
     * the step's start, a0 (the springs have slowed it by the step's end,
     * by how much depends on dt: Newton's rule on a would make the
     * restitution depend on the step): b = e |a0|. A pattern that started
     * the step moving out keeps at most that speed out (b = min(a, a0)),
     * so that the spring's energy beyond the slop, which the correction has
     * just discarded, does not come back as speed; one that turned in
     * during the step (thrust) bounces off its speed at the end. */
    double a0 = a;
    if (s0) {
        a0 = nw[0] * env->current[0] + nw[1] * env->current[1] + nw[2] * env->current[2];
        for (int k = 0; k < 6; k++)
            a0 += J[k] * s0->nu[k];
    }
    double b;
    if (a0 < 0)
        b = -e * a0;
    else if (a < 0)
        b = -e * a;
    else
        b = a < a0 ? a : a0;
    const double lambda = (b - a) * me;
    if (lambda == 0)
        return;
    apply_impulse(v, s, J, lambda);
    if (!(mu > 0) || !(lambda > 0))
        return;
    /* Coulomb friction at the mean point, against its sliding velocity. */
    const double nl = sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2]);
    if (!(nl > 0))
        return;
    double vw[3];
    point_velocity(s, env, R, rbar, vw);
    const double vn = (vw[0] * nw[0] + vw[1] * nw[1] + vw[2] * nw[2]) / (nl * nl);
    double vt[3] = {vw[0] - vn * nw[0], vw[1] - vn * nw[1], vw[2] - vn * nw[2]};
    const double st = sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
    if (!(st > 1e-12))
        return;
    const double tw[3] = {vt[0] / st, vt[1] / st, vt[2] / st};
    double Jt[6];
    rot_t(R, tw, Jt);
    cross(rbar, Jt, Jt + 3);
    const double mt = jacobian_mass(v, Jt);
    if (!(mt > 0))
        return;
    double lt = mu * lambda * nl; /* the normal impulse along the unit normal */
    if (lt > mt * st)
        lt = mt * st; /* stop the sliding, never reverse it */
    apply_impulse(v, s, Jt, -lt);
}

int dyn_constraints_project(const dyn_vehicle *v, const dyn_env *env, const dyn_state *s0,
                            dyn_state *s)
{
    static _Thread_local cand buf[MAX_POINTS];
    if (!dyn_env_constrained(env))
        return 0;
    int moved = 0;
    for (int it = 0; it < PROJ_ITERATIONS; it++) {
        double R[3][3];
        dyn_state_rotation(s, R);
        double worst = 0;
        int worst_feat = -1;
        cand deepest;
        memset(&deepest, 0, sizeof deepest);
        for (int feat = 0; feat < dyn_contact_slots(env); feat++) {
            if (!feature_on(env, feat))
                continue;
            const int n = gather(v, s, env, R, (dyn_feature)feat, buf);
            for (int j = 0; j < n; j++) {
                const int m = feat == DYN_FEAT_SURFACE ? DYN_MAT_SURFACE : buf[j].material;
                /* A floor above the ceiling (a beach, the coast) wins: the
                 * ceiling gives way where the ground stands out of the water. */
                const double excess = buf[j].depth - solve_table[m].slop +
                                      (feat == DYN_FEAT_SURFACE ? 0 : 1e-9);
                if (excess > worst) {
                    worst = excess;
                    deepest = buf[j];
                    worst_feat = feat;
                }
            }
        }
        if (!(worst > 1e-9))
            break;
        moved = 1;
        const int m = worst_feat == DYN_FEAT_SURFACE ? DYN_MAT_SURFACE : deepest.material;
        /* Move the body back along the obstacle's normal by the excess. */
        for (int k = 0; k < 3; k++)
            s->pos[k] += worst * deepest.n[k];
        if (solve_table[m].pattern) {
            /* The hard pattern of that obstacle, at the corrected state
             * (same attitude, so R holds): its points of hard materials. */
            const int n = gather(v, s, env, R, (dyn_feature)worst_feat, buf);
            int kept = 0;
            for (int j = 0; j < n; j++)
                if (solve_table[buf[j].material].pattern)
                    buf[kept++] = buf[j];
            if (kept == 0) {
                buf[0] = deepest; /* moved clear: the deepest point still bore it */
                kept = 1;
            }
            pattern_impulse(v, env, s0, s, R, buf, kept, solve_table[m].restitution,
                            mat_table[m].mu);
            continue;
        }
        /* Silt and the ceiling: take out the point's normal velocity
         * (restitution 0 at the backstop depth: the impulse projects nu onto
         * the contact's tangent plane in the mass metric, so it only removes
         * energy). Both signs: a point moving out has that speed from the
         * spring's excess over the step, which the projection has just
         * undone. */
        double vw[3];
        point_velocity(s, env, R, deepest.rb, vw);
        const double vn = vw[0] * deepest.n[0] + vw[1] * deepest.n[1] + vw[2] * deepest.n[2];
        if (vn != 0) {
            double nb[3];
            rot_t(R, deepest.n, nb);
            normal_impulse(v, s, deepest.rb, nb, vn);
        }
    }
    return moved;
}

double dyn_mechanical_energy(const dyn_vehicle *v, const dyn_state *s)
{
    const double ke = dyn_kinetic_energy(&v->mass_matrix[0][0], s->nu);
    double R[3][3];
    dyn_state_rotation(s, R);
    const double zg = s->pos[2] + R[2][0] * P(xG) + R[2][1] * P(yG) + R[2][2] * P(zG);
    const double zb = s->pos[2] + R[2][0] * P(xB) + R[2][1] * P(yB) + R[2][2] * P(zB);
    /* Weight does work going down (z grows): potential -W z_G; buoyancy the
     * opposite: +B z_B. */
    return ke - P(W) * zg + P(B) * zb;
}

/* ---- actuator limits ------------------------------------------------------- */

int dyn_command_clip_message(const dyn_vehicle *v, int act, double value, char *buf,
                             size_t size)
{
    if (act < 0 || act >= DYN_ACT_COUNT)
        return 0;
    const double lim = v->act_max[act];
    if (!(fabs(value) > lim * (1 + 1e-12)))
        return 0;
    if (buf && size) {
        if (act == DYN_ACT_RPM)
            snprintf(buf, size, "%s %.1f rpm clipped to the limit %.1f rpm",
                     dyn_actuator_name((dyn_actuator)act), value, value < 0 ? -lim : lim);
        else
            snprintf(buf, size, "%s %.1f deg clipped to the limit %.1f deg",
                     dyn_actuator_name((dyn_actuator)act), value / DYN_DEG,
                     (value < 0 ? -lim : lim) / DYN_DEG);
    }
    return 1;
}

int dyn_command_clipped_count(const dyn_vehicle *v, const dyn_command *cmd)
{
    int n = 0;
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        n += dyn_command_clip_message(v, a, cmd->act[a], NULL, 0);
    return n;
}
