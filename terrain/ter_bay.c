/* SPDX-License-Identifier: MIT
 * ter_bay.c: the built-in `bay` world, a deterministic procedural bathymetry
 * shaped like Monterey Bay, laid out so that the world origin (the grid's
 * centre, where the pilot and the demo start) is in the water:
 *
 *   - the origin is on the inner shelf, ~80 m deep, ~10 km west of the bay
 *     head's beach and ~2 km south-west of the canyon head;
 *   - the coast is a bay ~45 km across between two headlands (a peninsula on
 *     the south one), and beyond them it trends away north-east and
 *     south-east, so about two thirds of the grid is sea;
 *   - a ~16 km shelf to ~150 m, a continental slope to ~3.2 km, a rise and an
 *     abyssal plain to ~3.7 km in the west;
 *   - the canyon heads on the shelf 2.5 km north and 3 km east of the origin,
 *     runs west-south-west with meanders across shelf and slope (~400 m deep
 *     on the shelf, ~1 km at mid-slope) and opens ~70 km out onto a raised
 *     fan on the abyssal plain.
 *
 * All lengths scale with the grid's extent (k = extent / 307.2 km), so a
 * small test bay has the same features, only coarser. Noise is integer-hash
 * value noise (no rand()): the same seed gives the same grid bit for bit.
 *
 * Speed (the issue asks for about a second or less): everything that depends
 * on one axis only (coast per row, canyon axis per column) is tabulated, the
 * depth profile across the shelf is a lookup table in offshore distance, the
 * fBm keeps two lattice rows per octave and interpolates whole lattice cells
 * in straight loops, and normals use the grid's fast path. */
#include "ter.h"
#include "ter_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

ter_bay_desc ter_bay_default(void)
{
    ter_bay_desc d = {4097, 75.0, 1990u};
    return d;
}

static inline uint32_t hash3(uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t h = a * 0x8da6b343u ^ b * 0xd8163841u ^ c * 0xcb1ab31fu;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

/* Value in [-1, 1] at an integer lattice point. */
static inline float lat_val(int32_t i, int32_t j, uint32_t oct, uint32_t seed)
{
    return (float)(hash3((uint32_t)i, (uint32_t)j, oct * 7919u + seed) >> 8) * (2.0f / 16777216.0f) -
           1.0f;
}

static inline double smooth01(double t)
{
    if (t <= 0)
        return 0;
    if (t >= 1)
        return 1;
    return t * t * (3 - 2 * t);
}

/* 1-D fBm in about [-1, 1] for the coastline and the canyon meander. */
static double noise1(double x, uint32_t seed, int octaves)
{
    double s = 0, a = 1, f = 1;
    for (int o = 0; o < octaves; o++) {
        double xf = x * f;
        int32_t i = (int32_t)floor(xf);
        double t = smooth01(xf - i);
        double v0 = lat_val(i, 0, 100u + (uint32_t)o, seed), v1 = lat_val(i + 1, 0, 100u + (uint32_t)o, seed);
        s += a * (v0 + t * (v1 - v0));
        a *= 0.5;
        f *= 2;
    }
    return s * 0.5;
}

/* ------------------------------------------------------------ the layout */

/* Everything in km, scaled by k. */
typedef struct bay_shape {
    double k;
    uint32_t seed;
    double head_x, head_y;   /* canyon head */
    double shelf, slope;     /* widths across the shelf and the slope */
    double mouth_s;          /* along-canyon distance of the mouth (fan apex) */
} bay_shape;

static bay_shape bay_shape_of(const ter_bay_desc *d)
{
    bay_shape b;
    const double E = (d->posts - 1) * d->spacing / 1000.0; /* km side */
    b.k = E / 307.2;
    b.seed = d->seed;
    b.head_x = 2.5 * b.k;
    b.head_y = 3.0 * b.k;
    b.shelf = 16 * b.k;
    b.slope = 38 * b.k;
    b.mouth_s = 72 * b.k;
    return b;
}

/* Coast: east coordinate of the shoreline at north coordinate x (km),
 * without its small wiggles (coast_wiggle): a bay head at y ~ 10 k on
 * x = 0, headlands at x ~ +-28 k near y ~ -5 k, a peninsula on the south
 * headland, and beyond them a coast trending away at ~40 deg. The offshore
 * distance field follows this smooth line (so the shelf and the slope do not
 * streak row by row); the wiggles only move the shore itself. */
static double coast_y(const bay_shape *b, double x)
{
    const double k = b->k;
    double base = -12 * k + 1.2 * (sqrt(x * x + 60 * k * 60 * k) - 60 * k);
    double bay = 22 * k * exp(-(x / (17 * k)) * (x / (17 * k)));
    double pen = (x + 29 * k) / (5 * k);
    return base + bay - 4 * k * exp(-pen * pen);
}

static double coast_wiggle(const bay_shape *b, double x)
{
    return 1.2 * b->k * noise1(x / (9 * b->k), b->seed + 11u, 4);
}

/* Canyon axis (north coordinate, km) at along-canyon distance s (km west of
 * the head); trends WSW, meanders grow away from the head. */
static double canyon_x(const bay_shape *b, double s)
{
    const double k = b->k;
    if (s < 0)
        s = 0;
    return b->head_x - 0.22 * s +
           6 * k * noise1(s / (16 * k), b->seed + 23u, 3) * smooth01(s / (8 * k));
}

static double canyon_halfwidth(const bay_shape *b, double s)
{
    return 0.9 * b->k + 0.03 * (s > 0 ? s : 0);
}

/* Extra depth of the canyon axis (m) at s: ~150 m at the head, ~1 km on the
 * slope, fading out at the mouth; a rounded head 1 k east of the head. */
static double canyon_cut(const bay_shape *b, double s)
{
    const double k = b->k;
    if (s < -1 * k || s > b->mouth_s)
        return 0;
    double a = 150 + 900 * smooth01(s / (30 * k));
    a *= 1 - smooth01((s - (b->mouth_s - 30 * k)) / (30 * k));
    return a * smooth01((s + 1 * k) / (1 * k));
}

/* Depth profile across the margin (m, positive down) and noise amplitude, at
 * offshore distance dd (km, negative on land). */
static void profile(const bay_shape *b, double dd, double *z, double *namp)
{
    const double k = b->k, shelf = b->shelf, slope = b->slope;
    if (dd < 0) {
        double q = -dd / (8 * k);
        *z = -(3 + 700 * q / (1 + q));
        *namp = 30 + 300 * q / (1 + q);
    } else if (dd < shelf) {
        double t = dd / shelf;
        *z = 3 + 147 * t * (0.55 + 0.45 * t);
        *namp = 3 + 9 * t;
    } else if (dd < shelf + slope) {
        double t = (dd - shelf) / slope;
        *z = 150 + 3050 * smooth01(t);
        *namp = 12 + 150 * sin(TER_PI * t);
    } else {
        double t = (dd - shelf - slope) / (80 * k);
        *z = 3200 + 500 * (t < 1 ? t : 1);
        *namp = 25;
    }
}

int ter_bay_landmarks(const ter_bay_desc *d, ter_bay_landmark *out, int cap)
{
    bay_shape b = bay_shape_of(d);
    const double k = b.k;
    ter_bay_landmark lm[TER_BAY_LANDMARKS];
    int n = 0;
    lm[n++] = (ter_bay_landmark){"origin", 0, 0};
    lm[n++] = (ter_bay_landmark){"canyon_head", 1000 * b.head_x, 1000 * b.head_y};
    static const struct { const char *name; double s; } axis[] = {
        {"canyon_shelf", 8}, {"canyon_shelf_break", 16}, {"canyon_slope", 35},
        {"canyon_mouth", 72}};
    for (int i = 0; i < 4; i++) {
        double s = axis[i].s * k;
        lm[n++] = (ter_bay_landmark){axis[i].name, 1000 * canyon_x(&b, s), 1000 * (b.head_y - s)};
    }
    double fs = b.mouth_s + 18 * k;
    lm[n++] = (ter_bay_landmark){"fan", 1000 * canyon_x(&b, fs), 1000 * (b.head_y - fs)};
    lm[n++] = (ter_bay_landmark){"coast_east", 0, 1000 * (coast_y(&b, 0) + coast_wiggle(&b, 0))};
    for (int i = 0; i < n && i < cap; i++)
        out[i] = lm[i];
    return n;
}

/* Signed distance (km) from the smooth coast, positive at sea, on a coarse
 * (DG + 1)^2 lattice over the grid's extent: the shelf and the slope follow
 * the true distance from the shore, so their contours round off the bay and
 * the headlands the way real ones do. Brute force over coast samples, with
 * the search window cut by the best distance so far. */
#define DG 256
static int coast_distance(const bay_shape *b, double x0, double y0, double E, float *out)
{
    const double k = b->k, h = E / DG, cs = E / 1024;
    const double xa = x0 - 0.6 * E, xb = x0 + 1.6 * E;
    const int ns = (int)((xb - xa) / cs) + 1;
    double *cy = malloc(sizeof *cy * (size_t)ns);
    if (!cy)
        return 1;
    for (int i = 0; i < ns; i++)
        cy[i] = coast_y(b, xa + i * cs);
    (void)k;
    for (int i = 0; i <= DG; i++) {
        double x = x0 + i * h;
        int i0 = (int)lround((x - xa) / cs);
        for (int j = 0; j <= DG; j++) {
            double y = y0 + j * h;
            double dy = cy[i0] - y, best = dy * dy;
            for (int q = 1; q < ns; q++) {
                double ddx = q * cs;
                if (ddx * ddx >= best)
                    break;
                int lo = i0 - q, hi = i0 + q;
                if (lo >= 0) {
                    double e = cy[lo] - y, d2 = ddx * ddx + e * e;
                    best = d2 < best ? d2 : best;
                }
                if (hi < ns) {
                    double e = cy[hi] - y, d2 = ddx * ddx + e * e;
                    best = d2 < best ? d2 : best;
                }
            }
            out[i * (DG + 1) + j] = (float)(dy >= 0 ? sqrt(best) : -sqrt(best));
        }
    }
    free(cy);
    return 0;
}

/* ------------------------------------------------------------ generator */

#define NOCT 7
#define PROF_STEP 0.005 /* km per profile table entry (5 m at k = 1) */

ter_status ter_bay_generate(ter_grid *g, const ter_bay_desc *d)
{
    const int N = d->posts;
    const double sp = d->spacing;
    if (N < 2 || N > 20001 || !(sp > 0))
        return TER_ERR_ARG;
    ter_status s = ter_grid_create(g, N, N, sp, sp);
    if (s != TER_OK)
        return s;
    const bay_shape b = bay_shape_of(d);
    const double k = b.k;
    const uint32_t seed = d->seed;
    /* noise octaves: periods in posts (512 .. 8), amplitude weights */
    int period[NOCT];
    float amp[NOCT], wsum = 0;
    for (int o = 0; o < NOCT; o++) {
        period[o] = 512 >> o;
        amp[o] = powf(0.55f, (float)o);
        wsum += amp[o];
    }
    for (int o = 0; o < NOCT; o++)
        amp[o] /= wsum;
    /* profile table over offshore distance [dmin, dmax] km, step PROF_STEP k */
    const double E = (N - 1) * sp / 1000.0;
    const double dmin = -1.5 * E, dmax = 1.5 * E, pstep = PROF_STEP * k;
    const int np = (int)ceil((dmax - dmin) / pstep) + 2;
    const size_t Nz = (size_t)N;
    float *pz = malloc(sizeof *pz * (size_t)np), *pa = malloc(sizeof *pa * (size_t)np);
    float *yk = malloc(sizeof *yk * Nz), *cx = malloc(sizeof *cx * Nz);
    float *ciw = malloc(sizeof *ciw * Nz), *ca = malloc(sizeof *ca * Nz);
    float *acc = malloc(sizeof *acc * (Nz + 512));
    float *lat = malloc(sizeof *lat * 2 * NOCT * (Nz / 8 + 4));
    int *lat_row = malloc(sizeof *lat_row * NOCT);
    float *dfield = malloc(sizeof *dfield * (DG + 1) * (DG + 1));
    float *drow = malloc(sizeof *drow * Nz);
    int *dcol = malloc(sizeof *dcol * Nz);
    float *dcf = malloc(sizeof *dcf * Nz);
    if (!dfield || !drow || !dcol || !dcf ||
        coast_distance(&b, g->x0 / 1000.0, g->y0 / 1000.0, E, dfield)) {
        free(dfield); free(drow); free(dcol); free(dcf);
        dfield = NULL;
    }
    if (!dfield || !pz || !pa || !yk || !cx || !ciw || !ca || !acc || !lat || !lat_row) {
        free(pz); free(pa); free(yk); free(cx); free(ciw); free(ca); free(acc); free(lat);
        free(lat_row); free(dfield); free(drow); free(dcol); free(dcf);
        ter_grid_free(g);
        return TER_ERR_NOMEM;
    }
    for (int i = 0; i < np; i++) {
        double z, a;
        profile(&b, dmin + i * pstep, &z, &a);
        pz[i] = (float)z;
        pa[i] = (float)(a * 2.2);
    }
    /* per column: east coordinate, canyon axis, 1 / half width, cut depth */
    int c_lo = N, c_hi = -1; /* columns the canyon touches */
    for (int c = 0; c < N; c++) {
        double y = (g->y0 + c * sp) / 1000.0;
        yk[c] = (float)y;
        double sd = b.head_y - y; /* km west of the head */
        double a = canyon_cut(&b, sd);
        ca[c] = (float)a;
        cx[c] = (float)canyon_x(&b, sd);
        ciw[c] = (float)(1.0 / canyon_halfwidth(&b, sd));
        double fj = (y - g->y0 / 1000.0) / (E / DG);
        int dj = (int)fj;
        dj = dj < 0 ? 0 : (dj > DG - 1 ? DG - 1 : dj);
        dcol[c] = dj;
        dcf[c] = (float)(fj - dj);
        if (a > 0) {
            c_lo = c < c_lo ? c : c_lo;
            c_hi = c;
        }
    }
    /* the fan: a broad lobe raised on the abyssal plain past the mouth */
    const double fan_s = b.mouth_s + 18 * k;
    const double fan_x = canyon_x(&b, fan_s), fan_y = b.head_y - fan_s;
    const double fan_rx = 40 * k, fan_ry = 28 * k;
    size_t lstride = Nz / 8 + 4;
    for (int o = 0; o < NOCT; o++)
        lat_row[o] = INT32_MIN;
    for (int r = 0; r < N; r++) {
        const double x = (g->x0 + r * sp) / 1000.0;
        /* offshore distance: the coarse distance field, bilinear; the shore's
         * wiggles fade out over the first 12 k offshore */
        const double fi = (x - g->x0 / 1000.0) / (E / DG);
        int di = (int)fi;
        di = di < 0 ? 0 : (di > DG - 1 ? DG - 1 : di);
        const float dfi = (float)(fi - di);
        const float *d0 = dfield + (size_t)di * (DG + 1), *d1 = d0 + DG + 1;
        for (int c = 0; c < N; c++) {
            int j = dcol[c];
            float a = d0[j] + dcf[c] * (d0[j + 1] - d0[j]);
            float e = d1[j] + dcf[c] * (d1[j + 1] - d1[j]);
            drow[c] = a + dfi * (e - a);
        }
        const float wig = (float)coast_wiggle(&b, x), iwf = (float)(1.0 / (12 * k));
        /* fBm for this row: two lattice rows per octave, lerped across the
         * row, then each lattice cell interpolated in a straight loop */
        memset(acc, 0, sizeof *acc * (Nz + 512));
        for (int o = 0; o < NOCT; o++) {
            const int P = period[o];
            const int lr = r / P, nl = (N - 1) / P + 2;
            float *l0 = lat + (size_t)(2 * o) * lstride, *l1 = l0 + lstride;
            if (lat_row[o] != lr) {
                for (int j = 0; j < nl; j++) {
                    l0[j] = lat_val(lr, j, (uint32_t)o, seed);
                    l1[j] = lat_val(lr + 1, j, (uint32_t)o, seed);
                }
                lat_row[o] = lr;
            }
            const float fr = (float)smooth01((double)(r - lr * P) / P);
            const float A = amp[o], invP = 1.0f / (float)P;
            float wt[512];
            for (int t = 0; t < P; t++) {
                float u = (float)t * invP;
                wt[t] = u * u * (3.0f - 2.0f * u);
            }
            float v0 = l0[0] + fr * (l1[0] - l0[0]);
            for (int j = 0; j * P < N; j++) {
                float v1 = l0[j + 1] + fr * (l1[j + 1] - l0[j + 1]);
                float base = A * v0, dv = A * (v1 - v0);
                float *ac = acc + (size_t)j * P; /* acc has P spare floats past N */
                for (int t = 0; t < P; t++)
                    ac[t] += base + wt[t] * dv;
                v0 = v1;
            }
        }
        float *row = g->elev + (long)r * N;
        const float fdmin = (float)dmin, ipstep = (float)(1.0 / pstep);
        const float pmax = (float)(np - 2);
        for (int c = 0; c < N; c++) {
            float dd = drow[c], fw = 1.0f - dd * iwf;
            dd += wig * (fw < 0 ? 0 : (fw > 1 ? 1 : fw));
            float u = (dd - fdmin) * ipstep;
            u = u < 0 ? 0 : (u > pmax ? pmax : u);
            int i = (int)u;
            float f = u - (float)i;
            float z = pz[i] + f * (pz[i + 1] - pz[i]);
            float na = pa[i] + f * (pa[i + 1] - pa[i]);
            row[c] = -(z + na * acc[c]);
        }
        /* the canyon, only on the columns it touches; its walls are rougher */
        const float fx = (float)x;
        for (int c = c_lo; c <= c_hi; c++) {
            float t = (fx - cx[c]) * ciw[c];
            if (t > -1.0f && t < 1.0f) {
                float v = 1.0f - t * t;
                float dd = drow[c], fw = 1.0f - dd * iwf;
                dd += wig * (fw < 0 ? 0 : (fw > 1 ? 1 : fw));
                float u = (dd - fdmin) * ipstep;
                u = u < 0 ? 0 : (u > pmax ? pmax : u);
                int i = (int)u;
                float na = pa[i] + (u - (float)i) * (pa[i + 1] - pa[i]);
                row[c] -= ca[c] * v * v + 0.3f * v * na * acc[c];
            }
        }
        /* the fan */
        double ex = (x - fan_x) / fan_rx;
        if (ex > -1 && ex < 1) {
            for (int c = 0; c < N; c++) {
                double ey = (yk[c] - fan_y) / fan_ry, r2 = ex * ex + ey * ey;
                if (r2 < 1) {
                    double q = 1 - r2;
                    row[c] += (float)(300 * q * q);
                }
            }
        }
    }
    free(pz); free(pa); free(yk); free(cx); free(ciw); free(ca); free(acc); free(lat);
    free(lat_row); free(dfield); free(drow); free(dcol); free(dcf);
    snprintf(g->report.format, sizeof g->report.format, "bay (built in)");
    snprintf(g->geo.name, sizeof g->geo.name, "local metres (procedural bay, seed %u)", seed);
    ter__finish_range(g);
    ter__compute_normals(g, 0, g->rows);
    return TER_OK;
}
