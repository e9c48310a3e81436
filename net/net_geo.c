/* SPDX-License-Identifier: MIT
 * Geodesy for DIS through PROJ: the world is the plane tangent to the WGS84
 * ellipsoid at the world's geodetic origin (x north, y east, z down), and
 * PROJ's topocentric conversion maps it to and from geocentric (ECEF)
 * coordinates. That map is affine (a rotation and a shift), so velocities
 * and attitudes turn with one fixed rotation, which is taken from PROJ too:
 * the images of the world's unit axes. No geodetic formula is written here.
 *
 * DIS orientation (IEEE 1278.1-2012, 1.3.2 and Annex B): psi, theta, phi
 * are the z-y-x Euler angles that take the ECEF axes onto the body axes,
 * i.e. R_ecef_body = Rz(psi) Ry(theta) Rx(phi). */
#include "net.h"

#include <math.h>
#include <proj.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct net_geo {
    net_origin o;
    PJ_CONTEXT *ctx;
    PJ *topo; /* ECEF (forward) -> ENU metres at the origin */
    double axes[9]; /* R_ecef_world: columns are north, east, down in ECEF */
    net_geoid_state geoid;
    double undulation; /* N added to the origin's height, m */
    char geoid_why[200];
};

/* The built-in bay's floor is laid out like Monterey Bay with its origin on
 * the inner shelf, 2.5 km south-west of the canyon head and 9.8 km west of
 * the beach; the real canyon head is off Moss Landing (36.80 N, 121.79 W),
 * so the origin is put 9.8 km west of the beach there. */
net_origin net_origin_bay(void)
{
    net_origin o = {36.7900, -121.9000, 0.0, "", NET_HEIGHT_MSL};
    snprintf(o.source, sizeof o.source,
             "stated origin of the bay: 36.7900 N, 121.9000 W, sea level (Monterey Bay inner "
             "shelf)");
    return o;
}

/* The NPS pool (Naval Postgraduate School, Monterey, California), where the
 * thesis's vehicle swam: the campus natatorium, to about 100 m. */
net_origin net_origin_pool(void)
{
    net_origin o = {36.5955, -121.8755, 0.0, "", NET_HEIGHT_MSL};
    snprintf(o.source, sizeof o.source,
             "stated origin of the pool: 36.5955 N, 121.8755 W, sea level (the NPS pool, "
             "Monterey)");
    return o;
}

static void set_err(char *err, size_t n, const char *msg, PJ_CONTEXT *ctx)
{
    if (!err || !n)
        return;
    int code = ctx ? proj_context_errno(ctx) : 0;
    if (code)
        snprintf(err, n, "%s (PROJ: %s)", msg, proj_context_errno_string(ctx, code));
    else
        snprintf(err, n, "%s", msg);
}

/* Transform (e, n) in the CRS named `crs` to WGS84 lon/lat degrees. */
static int crs_to_wgs84(const char *crs, double e, double n, double *lon, double *lat, char *err,
                        size_t err_size)
{
    PJ_CONTEXT *ctx = proj_context_create();
    proj_log_level(ctx, PJ_LOG_NONE);
    PJ *p = proj_create_crs_to_crs(ctx, crs, "EPSG:4326", NULL);
    PJ *norm = p ? proj_normalize_for_visualization(ctx, p) : NULL;
    int rc = -1;
    if (!norm) {
        char msg[300];
        snprintf(msg, sizeof msg, "PROJ does not know the CRS '%s'", crs);
        set_err(err, err_size, msg, ctx);
    } else {
        PJ_COORD c = proj_coord(e, n, 0, 0);
        PJ_COORD r = proj_trans(norm, PJ_FWD, c);
        if (!isfinite(r.lp.lam) || !isfinite(r.lp.phi) || r.v[0] == HUGE_VAL) {
            char msg[300];
            snprintf(msg, sizeof msg, "PROJ cannot convert (%g, %g) from '%s' to WGS84", e, n,
                     crs);
            set_err(err, err_size, msg, ctx);
        } else {
            *lon = r.v[0];
            *lat = r.v[1];
            rc = 0;
        }
    }
    proj_destroy(norm);
    proj_destroy(p);
    proj_context_destroy(ctx);
    return rc;
}

int net_origin_from_grid(const ter_grid *g, net_origin *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    if (g->geo.crs == TER_CRS_NONE) {
        snprintf(err, err_size,
                 "the terrain has no georeference (%s): give the world's origin with "
                 "--dis-origin LAT,LON",
                 g->geo.name);
        return -1;
    }
    /* World (0, 0) is at fractional post (row, col) = (-x0 / dy, -y0 / dx). */
    const double col = -g->y0 / g->dx, row = -g->x0 / g->dy;
    const double e = g->geo.east0 + col * g->geo.step_e;
    const double n = g->geo.north0 + row * g->geo.step_n;
    /* An "AUTH:CODE" first word names the CRS for PROJ. */
    char crs[96] = "";
    if (strchr(g->geo.name, ':')) {
        sscanf(g->geo.name, "%95s", crs);
    }
    double lon = e, lat = n;
    if (g->geo.crs == TER_CRS_PROJECTED || crs[0]) {
        if (!crs[0]) {
            snprintf(err, err_size,
                     "the terrain's projected georeference names no CRS ('%s'): give the "
                     "world's origin with --dis-origin LAT,LON",
                     g->geo.name);
            return -1;
        }
        if (crs_to_wgs84(crs, e, n, &lon, &lat, err, err_size) != 0)
            return -1;
    }
    if (!(fabs(lat) <= 90) || !(fabs(lon) <= 540)) {
        snprintf(err, err_size, "the terrain's georeference gives latitude %g, longitude %g", lat,
                 lon);
        return -1;
    }
    out->lat = lat;
    out->lon = lon;
    out->h = 0;
    snprintf(out->source, sizeof out->source, "terrain georeference (%s): %.6f N, %.6f E", 
             g->geo.name, lat, lon);
    return 0;
}

int net_origin_for_world(const char *name, const ter_grid *grid, net_origin *out, char *err,
                         size_t err_size)
{
    if (name && strcmp(name, "pool") == 0) {
        *out = net_origin_pool();
        return 0;
    }
    if (!name || !strcmp(name, "open") || !strcmp(name, "sea") || !strcmp(name, "bay") ||
        !strcmp(name, "flat")) {
        *out = net_origin_bay();
        return 0;
    }
    if (!grid) {
        snprintf(err, err_size, "%s: no terrain loaded to take the origin from", name);
        return -1;
    }
    if (net_origin_from_grid(grid, out, err, err_size) != 0) {
        char why[400];
        snprintf(why, sizeof why, "%s", err);
        snprintf(err, err_size, "%s: %s", name, why);
        return -1;
    }
    return 0;
}

int net_geoid_undulation(double lat, double lon, double *n, char *err, size_t err_size)
{
    /* vgridshift with multiplier +1 adds the grid's N to a height: from
     * orthometric (above the geoid) to ellipsoidal. Naming the grid makes a
     * missing file an error (proj_create_crs_to_crs would quietly fall back
     * to a "ballpark" no-op instead). */
    PJ_CONTEXT *ctx = proj_context_create();
    proj_log_level(ctx, PJ_LOG_NONE);
    PJ *p = proj_create(ctx, "+proj=vgridshift +grids=" NET_GEOID_GRID " +multiplier=1");
    int rc = -1;
    if (!p) {
        set_err(err, err_size, "PROJ cannot open the geoid grid " NET_GEOID_GRID
                " (Debian package proj-data)", ctx);
    } else {
        PJ_COORD c = proj_coord(proj_torad(lon), proj_torad(lat), 0, 0);
        PJ_COORD r = proj_trans(p, PJ_FWD, c);
        if (!isfinite(r.xyz.z) || r.v[0] == HUGE_VAL || fabs(r.xyz.z) > 200) {
            char msg[200];
            snprintf(msg, sizeof msg, "the geoid grid " NET_GEOID_GRID " has no value at %g, %g",
                     lat, lon);
            set_err(err, err_size, msg, ctx);
        } else {
            *n = r.xyz.z;
            rc = 0;
        }
    }
    proj_destroy(p);
    proj_context_destroy(ctx);
    return rc;
}

net_geoid_state net_geo_geoid(const net_geo *g, double *n, char *why, size_t why_size)
{
    if (n)
        *n = g->undulation;
    if (why && why_size)
        snprintf(why, why_size, "%s", g->geoid_why);
    return g->geoid;
}

net_geo *net_geo_create(const net_origin *o, char *err, size_t err_size)
{
    if (!(fabs(o->lat) <= 90) || !isfinite(o->lon) || !isfinite(o->h)) {
        snprintf(err, err_size, "origin latitude %g, longitude %g, height %g is not a place",
                 o->lat, o->lon, o->h);
        return NULL;
    }
    net_geo *g = calloc(1, sizeof *g);
    if (!g) {
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    g->o = *o;
    g->geoid = NET_GEOID_NOT_ASKED;
    if (o->height_ref == NET_HEIGHT_MSL) {
        /* Sea level is the geoid: the world's z = 0 plane touches it at the
         * origin. One N for the whole world keeps the map affine (dead
         * reckoning in world and ECEF stays the same); N varies by tens of
         * centimetres across a bay (docs/dis.md). */
        g->geoid = net_geoid_undulation(o->lat, o->lon, &g->undulation, g->geoid_why,
                                        sizeof g->geoid_why) == 0
                       ? NET_GEOID_APPLIED
                       : NET_GEOID_MISSING;
        if (g->geoid != NET_GEOID_APPLIED)
            g->undulation = 0;
    }
    g->ctx = proj_context_create();
    proj_log_level(g->ctx, PJ_LOG_NONE);
    char def[256];
    snprintf(def, sizeof def, "+proj=topocentric +ellps=WGS84 +lat_0=%.12f +lon_0=%.12f +h_0=%.6f",
             o->lat, o->lon, o->h + g->undulation);
    g->topo = proj_create(g->ctx, def);
    if (!g->topo) {
        set_err(err, err_size, "PROJ refused the topocentric conversion", g->ctx);
        net_geo_destroy(g);
        return NULL;
    }
    /* The rotation: where the world's axes go. The map is affine, so the
     * difference of two images is exact up to rounding; 1 km baselines keep
     * that rounding at 1e-12 relative. */
    double w0[3] = {0, 0, 0}, e0[3];
    if (net_geo_world_to_ecef(g, w0, e0) != 0) {
        set_err(err, err_size, "PROJ cannot place the origin", g->ctx);
        net_geo_destroy(g);
        return NULL;
    }
    for (int k = 0; k < 3; k++) {
        double w[3] = {0, 0, 0}, e[3] = {0, 0, 0};
        w[k] = 1000.0;
        if (net_geo_world_to_ecef(g, w, e) != 0) {
            set_err(err, err_size, "PROJ cannot place the world's axes", g->ctx);
            net_geo_destroy(g);
            return NULL;
        }
        for (int i = 0; i < 3; i++)
            g->axes[i * 3 + k] = (e[i] - e0[i]) / 1000.0;
    }
    /* Orthonormalise (Gram-Schmidt) against the last rounding. */
    for (int k = 0; k < 3; k++) {
        for (int j = 0; j < k; j++) {
            double d = 0;
            for (int i = 0; i < 3; i++)
                d += g->axes[i * 3 + k] * g->axes[i * 3 + j];
            for (int i = 0; i < 3; i++)
                g->axes[i * 3 + k] -= d * g->axes[i * 3 + j];
        }
        double len = 0;
        for (int i = 0; i < 3; i++)
            len += g->axes[i * 3 + k] * g->axes[i * 3 + k];
        len = sqrt(len);
        for (int i = 0; i < 3; i++)
            g->axes[i * 3 + k] /= len;
    }
    return g;
}

void net_geo_destroy(net_geo *g)
{
    if (!g)
        return;
    proj_destroy(g->topo);
    proj_context_destroy(g->ctx);
    free(g);
}

int net_geo_world_to_ecef(net_geo *g, const double world[3], double ecef[3])
{
    /* world (north, east, down) -> topocentric (east, north, up) */
    PJ_COORD c = proj_coord(world[1], world[0], -world[2], 0);
    PJ_COORD r = proj_trans(g->topo, PJ_INV, c);
    if (!isfinite(r.xyz.x) || !isfinite(r.xyz.y) || !isfinite(r.xyz.z) || r.v[0] == HUGE_VAL)
        return -1;
    ecef[0] = r.xyz.x;
    ecef[1] = r.xyz.y;
    ecef[2] = r.xyz.z;
    return 0;
}

int net_geo_ecef_to_world(net_geo *g, const double ecef[3], double world[3])
{
    PJ_COORD c = proj_coord(ecef[0], ecef[1], ecef[2], 0);
    PJ_COORD r = proj_trans(g->topo, PJ_FWD, c);
    if (!isfinite(r.enu.e) || !isfinite(r.enu.n) || !isfinite(r.enu.u) || r.v[0] == HUGE_VAL)
        return -1;
    world[0] = r.enu.n;
    world[1] = r.enu.e;
    world[2] = -r.enu.u;
    return 0;
}

void net_geo_world_axes(const net_geo *g, double r[9]) { memcpy(r, g->axes, sizeof g->axes); }

static void mat_mul(const double a[9], const double b[9], double c[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
}

static void mat_tmul(const double a[9], const double b[9], double c[9]) /* a^T b */
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[i * 3 + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
}

void net_rot_from_euler(double phi, double theta, double psi, double r[9])
{
    const double cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = cos(psi),
                 sp = sin(psi);
    r[0] = cp * ct;
    r[1] = cp * st * sf - sp * cf;
    r[2] = cp * st * cf + sp * sf;
    r[3] = sp * ct;
    r[4] = sp * st * sf + cp * cf;
    r[5] = sp * st * cf - cp * sf;
    r[6] = -st;
    r[7] = ct * sf;
    r[8] = ct * cf;
}

void net_rot_to_euler(const double r[9], double *phi, double *theta, double *psi)
{
    double s = -r[6];
    if (s > 1)
        s = 1;
    if (s < -1)
        s = -1;
    *theta = asin(s);
    *phi = atan2(r[7], r[8]);
    *psi = atan2(r[3], r[0]);
}

void net_rot_from_quat(const double q[4], double r[9])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    r[0] = 1 - 2 * (y * y + z * z);
    r[1] = 2 * (x * y - w * z);
    r[2] = 2 * (x * z + w * y);
    r[3] = 2 * (x * y + w * z);
    r[4] = 1 - 2 * (x * x + z * z);
    r[5] = 2 * (y * z - w * x);
    r[6] = 2 * (x * z - w * y);
    r[7] = 2 * (y * z + w * x);
    r[8] = 1 - 2 * (x * x + y * y);
}

double net_rot_angle_between(const double a[9], const double b[9])
{
    /* atan2 of the rotation's sine and cosine: accurate at small angles,
     * where acos of the trace alone loses half the digits. */
    double m[9];
    mat_tmul(a, b, m);
    const double c = 0.5 * (m[0] + m[4] + m[8] - 1);
    const double sx = m[7] - m[5], sy = m[2] - m[6], sz = m[3] - m[1];
    const double s = 0.5 * sqrt(sx * sx + sy * sy + sz * sz);
    return atan2(s, c);
}

void net_geo_orientation_to_dis(const net_geo *g, const double r_world_body[9], double ori[3])
{
    double r[9];
    mat_mul(g->axes, r_world_body, r);
    double phi, theta, psi;
    net_rot_to_euler(r, &phi, &theta, &psi);
    ori[0] = psi;
    ori[1] = theta;
    ori[2] = phi;
}

void net_geo_orientation_from_dis(const net_geo *g, const double ori[3], double r_world_body[9])
{
    double r[9];
    net_rot_from_euler(ori[2], ori[1], ori[0], r);
    mat_tmul(g->axes, r, r_world_body);
}
