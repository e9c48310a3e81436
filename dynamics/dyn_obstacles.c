/* SPDX-License-Identifier: MIT
 * Unplanned obstacles (thesis chapter I: "unplanned obstacles"): spheres
 * (a moored mine), vertical cylinders (a pile, a rock pinnacle) and boxes
 * turned about the vertical (a wreck), solid to the contacts exactly as the
 * pool's walls are: their points go through the same springs, the same
 * contact solver after each step and the same material tables
 * (dyn_constraints.c; docs/constraints.md, "Obstacles"). Here: their
 * geometry (signed distance and normal, ray casts for the sonar) and the
 * gather of the vehicle's points inside one of them.
 *
 * Pure functions of their arguments: called from every stepping thread. */
#include "dyn.h"
#include "dyn_constraints.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char *dyn_obstacle_shape_name(dyn_obstacle_shape s)
{
    static const char *const n[] = {"sphere", "cylinder", "box"};
    return s >= 0 && s < DYN_OBST_SHAPE_COUNT ? n[s] : "?";
}

int dyn_obstacle_finish(dyn_obstacle *o, char *why, size_t size)
{
    const double lim = DYN_OBSTACLE_MIN_HALF;
    int ok = isfinite(o->c[0]) && isfinite(o->c[1]) && isfinite(o->c[2]) && isfinite(o->yaw);
    if (!ok) {
        snprintf(why, size, "its position is not finite");
        return -1;
    }
    if (o->material != DYN_MAT_ROCK && o->material != DYN_MAT_SAND &&
        o->material != DYN_MAT_CONCRETE) {
        snprintf(why, size, "material %s: an obstacle is rock, sand or concrete",
                 dyn_material_name((dyn_material)o->material));
        return -1;
    }
    switch (o->shape) {
    case DYN_OBST_SPHERE:
        if (!(o->radius >= lim && isfinite(o->radius))) {
            snprintf(why, size, "radius %g m: at least %g m", o->radius, lim);
            return -1;
        }
        o->bound = o->radius;
        break;
    case DYN_OBST_CYLINDER:
        if (!(o->radius >= lim && isfinite(o->radius)) || !(o->half[2] >= lim && isfinite(o->half[2]))) {
            snprintf(why, size, "radius %g m, height %g m: at least %g and %g m", o->radius,
                     2 * o->half[2], lim, 2 * lim);
            return -1;
        }
        o->bound = hypot(o->radius, o->half[2]);
        break;
    case DYN_OBST_BOX:
        for (int k = 0; k < 3; k++)
            if (!(o->half[k] >= lim && isfinite(o->half[k]))) {
                snprintf(why, size, "sides %g x %g x %g m: each at least %g m", 2 * o->half[0],
                         2 * o->half[1], 2 * o->half[2], 2 * lim);
                return -1;
            }
        o->bound = sqrt(o->half[0] * o->half[0] + o->half[1] * o->half[1] +
                        o->half[2] * o->half[2]);
        break;
    default:
        snprintf(why, size, "unknown shape %d", o->shape);
        return -1;
    }
    o->cyaw = cos(o->yaw);
    o->syaw = sin(o->yaw);
    return 0;
}

/* World to the obstacle's own axes (its length along x) and back: a turn
 * about the vertical. */
static void to_local(const dyn_obstacle *o, const double p[3], double l[3])
{
    const double dx = p[0] - o->c[0], dy = p[1] - o->c[1];
    l[0] = o->cyaw * dx + o->syaw * dy;
    l[1] = -o->syaw * dx + o->cyaw * dy;
    l[2] = p[2] - o->c[2];
}

static void dir_to_world(const dyn_obstacle *o, const double l[3], double w[3])
{
    w[0] = o->cyaw * l[0] - o->syaw * l[1];
    w[1] = o->syaw * l[0] + o->cyaw * l[1];
    w[2] = l[2];
}

static double sgn(double x) { return x < 0 ? -1.0 : 1.0; }

/* The signed distance of a box of half sizes h at the origin, and its
 * gradient (outward unit normal of the nearest face, edge or corner). */
static double box_distance(const double l[3], const double h[3], int dims, double g[3])
{
    double q[3] = {0, 0, 0};
    for (int k = 0; k < dims; k++)
        q[k] = fabs(l[k]) - h[k];
    double out2 = 0;
    int worst = 0;
    for (int k = 0; k < dims; k++) {
        if (q[k] > 0)
            out2 += q[k] * q[k];
        if (q[k] > q[worst])
            worst = k;
    }
    g[0] = g[1] = g[2] = 0;
    if (out2 > 0) {
        const double d = sqrt(out2);
        for (int k = 0; k < dims; k++)
            g[k] = q[k] > 0 ? sgn(l[k]) * q[k] / d : 0;
        return d;
    }
    g[worst] = sgn(l[worst]);
    return q[worst];
}

double dyn_obstacle_distance(const dyn_obstacle *o, const double p[3], double normal[3])
{
    if (o->shape == DYN_OBST_SPHERE) {
        const double d[3] = {p[0] - o->c[0], p[1] - o->c[1], p[2] - o->c[2]};
        const double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (r > 1e-12) {
            for (int k = 0; k < 3; k++)
                normal[k] = d[k] / r;
        } else {
            normal[0] = normal[1] = 0;
            normal[2] = -1; /* at the centre: out through the top */
        }
        return r - o->radius;
    }
    double l[3], g[3];
    to_local(o, p, l);
    double dist;
    if (o->shape == DYN_OBST_CYLINDER) {
        /* A 2-D box in (radial distance, height). */
        const double rr = hypot(l[0], l[1]);
        const double q2[3] = {rr, l[2], 0}, h2[3] = {o->radius, o->half[2], 0};
        double g2[3];
        dist = box_distance(q2, h2, 2, g2);
        const double ux = rr > 1e-12 ? l[0] / rr : 1, uy = rr > 1e-12 ? l[1] / rr : 0;
        g[0] = g2[0] * ux;
        g[1] = g2[0] * uy;
        g[2] = g2[1];
    } else {
        dist = box_distance(l, o->half, 3, g);
    }
    dir_to_world(o, g, normal);
    return dist;
}

/* Slab test of the ray l + t d against |x_k| <= h_k for k < dims. */
static int slabs(const double l[3], const double d[3], const double h[3], int dims, double *t0,
                 double *t1)
{
    for (int k = 0; k < dims; k++) {
        if (fabs(d[k]) < 1e-15) {
            if (fabs(l[k]) > h[k])
                return 0;
            continue;
        }
        double a = (-h[k] - l[k]) / d[k], b = (h[k] - l[k]) / d[k];
        if (a > b) {
            const double t = a;
            a = b;
            b = t;
        }
        if (a > *t0)
            *t0 = a;
        if (b < *t1)
            *t1 = b;
        if (*t0 > *t1)
            return 0;
    }
    return 1;
}

double dyn_obstacle_ray(const dyn_obstacle *o, const double p[3], const double d[3],
                        double tmax)
{
    /* The bounding sphere first: most rays miss most obstacles. */
    const double oc[3] = {p[0] - o->c[0], p[1] - o->c[1], p[2] - o->c[2]};
    const double b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
    const double cb = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - o->bound * o->bound;
    if (cb > 0 && (b > 0 || b * b - cb < 0))
        return INFINITY;
    double t0 = 0, t1 = tmax;
    if (o->shape == DYN_OBST_SPHERE) {
        const double disc = b * b - cb;
        if (disc < 0)
            return INFINITY;
        const double sq = sqrt(disc);
        double t = -b - sq;
        if (t < 0)
            t = -b + sq >= 0 ? 0 : INFINITY;
        return t <= tmax ? t : INFINITY;
    }
    double l[3], dl[3];
    to_local(o, p, l);
    dl[0] = o->cyaw * d[0] + o->syaw * d[1];
    dl[1] = -o->syaw * d[0] + o->cyaw * d[1];
    dl[2] = d[2];
    if (o->shape == DYN_OBST_BOX)
        return slabs(l, dl, o->half, 3, &t0, &t1) ? t0 : INFINITY;
    /* Cylinder: the height slab and the circle. */
    const double hz[3] = {0, 0, o->half[2]};
    const double lz[3] = {0, 0, l[2]}, dz[3] = {0, 0, dl[2]};
    if (!slabs(lz, dz, hz, 3, &t0, &t1))
        return INFINITY;
    const double A = dl[0] * dl[0] + dl[1] * dl[1];
    const double B = l[0] * dl[0] + l[1] * dl[1];
    const double C = l[0] * l[0] + l[1] * l[1] - o->radius * o->radius;
    if (A < 1e-15) {
        if (C > 0)
            return INFINITY;
    } else {
        const double disc = B * B - A * C;
        if (disc < 0)
            return INFINITY;
        const double sq = sqrt(disc);
        const double a = (-B - sq) / A, c = (-B + sq) / A;
        if (a > t0)
            t0 = a;
        if (c < t1)
            t1 = c;
    }
    return t0 <= t1 ? t0 : INFINITY;
}

/* ---- contacts ---------------------------------------------------------- */

static void rot(double R[3][3], const double b[3], double w[3])
{
    for (int i = 0; i < 3; i++)
        w[i] = R[i][0] * b[0] + R[i][1] * b[1] + R[i][2] * b[2];
}

static void rot_t(double R[3][3], const double w[3], double b[3])
{
    for (int i = 0; i < 3; i++)
        b[i] = R[0][i] * w[0] + R[1][i] * w[1] + R[2][i] * w[2];
}

/* The point of the elliptic section x = x0, (y/ay)^2 + (z/az)^2 <= 1
 * furthest along the body direction u (the stations' support point). */
static void ellipse_support(double x0, double ay, double az, const double u[3], double out[3])
{
    const double sy = ay * u[1], sz = az * u[2];
    const double den = sqrt(sy * sy + sz * sz);
    out[0] = x0;
    out[1] = den > 1e-12 ? ay * sy / den : 0;
    out[2] = den > 1e-12 ? az * sz / den : 0;
}

/* The furthest any contact point lies from the body origin. */
static double vehicle_reach(const dyn_vehicle *v, double fins[DYN_FIN_POINTS][3])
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
    return sqrt(r2);
}

/* Stations, then the half-way sections between them (so that a mine
 * smaller than the station spacing is not missed by the hull's side),
 * then the fin tips. Body point codes: station i, DYN_MAX_STATIONS + fin,
 * DYN_MAX_STATIONS + DYN_FIN_POINTS + i for the section between i, i+1. */
int dyn_obstacle_gather(const dyn_vehicle *v, const dyn_state *s, const dyn_obstacle *o,
                        double R[3][3], dyn_cand *out)
{
    double fins[DYN_FIN_POINTS][3];
    dyn_fin_points(v, fins);
    /* Broad phase: out of the hull's reach, one distance test. */
    const double dc[3] = {s->pos[0] - o->c[0], s->pos[1] - o->c[1], s->pos[2] - o->c[2]};
    const double reach = vehicle_reach(v, fins) + o->bound + 1e-6;
    if (dc[0] * dc[0] + dc[1] * dc[1] + dc[2] * dc[2] > reach * reach)
        return 0;
    const int n = v->station_count;
    int count = 0;
    for (int i = 0; i < 2 * n - 1 + DYN_FIN_POINTS; i++) {
        double rb[3];
        int code;
        if (i < n || (i >= n + DYN_FIN_POINTS)) {
            double x0, ay, az;
            if (i < n) {
                x0 = v->station_x[i];
                ay = v->station_b[i] / 2;
                az = v->station_h[i] / 2;
                code = i;
            } else {
                const int j = i - n - DYN_FIN_POINTS;
                x0 = 0.5 * (v->station_x[j] + v->station_x[j + 1]);
                ay = 0.25 * (v->station_b[j] + v->station_b[j + 1]);
                az = 0.25 * (v->station_h[j] + v->station_h[j + 1]);
                code = DYN_MAX_STATIONS + DYN_FIN_POINTS + j;
            }
            /* The section's deepest point towards the obstacle: along the
             * inward normal at the point nearest the section's centre. */
            const double cb[3] = {x0, 0, 0};
            double cw[3], nrm[3], ub[3];
            rot(R, cb, cw);
            for (int k = 0; k < 3; k++)
                cw[k] += s->pos[k];
            dyn_obstacle_distance(o, cw, nrm);
            const double into[3] = {-nrm[0], -nrm[1], -nrm[2]};
            rot_t(R, into, ub);
            ellipse_support(x0, ay, az, ub, rb);
        } else {
            memcpy(rb, fins[i - n], sizeof rb);
            code = DYN_MAX_STATIONS + (i - n);
        }
        double pw[3], nrm[3];
        rot(R, rb, pw);
        for (int k = 0; k < 3; k++)
            pw[k] += s->pos[k];
        double pen = -dyn_obstacle_distance(o, pw, nrm);
        if (i < n || i >= n + DYN_FIN_POINTS) {
            /* Against a curved face the section's centre can be deeper
             * than its support point (a bow meeting a pile face-on: the
             * support point of a disk seen edge-on jumps to its rim at the
             * slightest turn). */
            const double cb[3] = {rb[0], 0, 0};
            double cw[3], cn[3];
            rot(R, cb, cw);
            for (int k = 0; k < 3; k++)
                cw[k] += s->pos[k];
            const double pc = -dyn_obstacle_distance(o, cw, cn);
            if (pc > pen) {
                pen = pc;
                memcpy(pw, cw, sizeof pw);
                memcpy(rb, cb, sizeof rb);
                memcpy(nrm, cn, sizeof nrm);
            }
        }
        if (!(pen > 0))
            continue;
        dyn_cand *c = &out[count++];
        memcpy(c->pw, pw, sizeof pw);
        memcpy(c->rb, rb, sizeof rb);
        memcpy(c->n, nrm, sizeof nrm);
        c->depth = pen;
        c->material = o->material;
        c->point = code;
    }
    return count;
}
