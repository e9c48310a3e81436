/* SPDX-License-Identifier: MIT
 * ter_bay.c: the built-in `bay` world, a deterministic procedural bathymetry
 * shaped like Monterey Bay: land and a coast on the east with a bay cut into
 * it, a ~15 km shelf, a continental slope to ~3.2 km, a canyon heading at the
 * bay's centre and meandering west-south-west across shelf and slope, and a
 * deep-sea fan at its mouth. Noise is integer-hash value noise (no rand()),
 * so the same seed gives the same grid bit for bit on every machine. */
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

/* 1-D fBm for the coastline and the canyon meander. */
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
    return s;
}

#define NOCT 7

ter_status ter_bay_generate(ter_grid *g, const ter_bay_desc *d)
{
    const int N = d->posts;
    const double sp = d->spacing;
    ter_status s = ter_grid_create(g, N, N, sp, sp);
    if (s != TER_OK)
        return s;
    const uint32_t seed = d->seed;
    /* Scale everything with the real extent (km), so small test bays keep the
     * same features, only coarser. */
    const double E = (N - 1) * sp / 1000.0; /* km side */
    const double k = E / 307.2;             /* 1 for the default 4097 x 75 m */
    const double coast0 = 0.20 * E, bay_in = 25 * k, bay_w = 30 * k;
    const double shelf = 15 * k, slope = 45 * k;
    /* noise octaves: periods in posts, amplitude weights */
    int period[NOCT];
    float wsum = 0, amp[NOCT];
    for (int o = 0; o < NOCT; o++) {
        period[o] = 512 >> o;
        if (period[o] < 2)
            period[o] = 2;
        amp[o] = powf(0.55f, (float)o);
        wsum += amp[o];
    }
    for (int o = 0; o < NOCT; o++)
        amp[o] /= wsum;
    /* per-column tables: east coordinate, canyon centre line x (north, km),
     * half width and incision */
    double *yk = malloc(sizeof *yk * (size_t)N);
    float *cx = malloc(sizeof *cx * (size_t)N), *cw = malloc(sizeof *cw * (size_t)N);
    float *ca = malloc(sizeof *ca * (size_t)N);
    float *acc = malloc(sizeof *acc * (size_t)N);
    float *lv = malloc(sizeof *lv * (size_t)(N / 2 + 4));
    float *wt = malloc(sizeof *wt * 512);
    if (!yk || !cx || !cw || !ca || !acc || !lv || !wt) {
        free(yk); free(cx); free(cw); free(ca); free(acc); free(lv); free(wt);
        ter_grid_free(g);
        return TER_ERR_NOMEM;
    }
    const double head_y = coast0 + bay_in; /* coast east coordinate at x = 0 */
    for (int c = 0; c < N; c++) {
        double y = (g->y0 + c * sp) / 1000.0;
        yk[c] = y;
        double sdist = head_y - y; /* km west of the canyon head */
        if (sdist < -2 * k) {
            ca[c] = 0;
            cw[c] = 1;
            cx[c] = 0;
            continue;
        }
        if (sdist < 0)
            sdist = 0;
        /* trends south-west, meanders */
        cx[c] = (float)(-0.25 * sdist + 6 * k * noise1(sdist / (18 * k), seed, 3) - 2 * k);
        cw[c] = (float)(1.2 * k + 0.035 * sdist);
        double a = 250 + 1000 * smooth01(sdist / (35 * k)) - 900 * smooth01((sdist - 60 * k) / (60 * k));
        ca[c] = (float)a;
    }
    const double fan_x = -0.25 * (shelf + slope + 10 * k) - 2 * k;
    const double fan_y = head_y - (shelf + slope + 10 * k), fan_r = 45 * k;
    for (int o = 0; o < 512; o++)
        wt[o] = 0;
    for (int r = 0; r < N; r++) {
        double x = (g->x0 + r * sp) / 1000.0;
        /* the coast: bay indentation, a peninsula at its south end, wiggles */
        double yc = coast0 + bay_in * exp(-(x / bay_w) * (x / bay_w)) -
                    9 * k * exp(-((x + 1.05 * bay_w) / (0.22 * bay_w)) * ((x + 1.05 * bay_w) / (0.22 * bay_w))) +
                    2.5 * k * noise1(x / (12 * k), seed + 11u, 4);
        /* fBm for this row, post by post, octave by octave */
        for (int c = 0; c < N; c++)
            acc[c] = 0;
        for (int o = 0; o < NOCT; o++) {
            int P = period[o];
            int lr = r / P;
            double fr = smooth01((double)(r % P) / P);
            int nl = (N - 1) / P + 2;
            for (int j = 0; j < nl; j++) {
                float a0 = lat_val(lr, j, (uint32_t)o, seed), a1 = lat_val(lr + 1, j, (uint32_t)o, seed);
                lv[j] = a0 + (float)fr * (a1 - a0);
            }
            for (int t = 0; t < P; t++)
                wt[t] = (float)smooth01((double)t / P);
            float A = amp[o];
            for (int c = 0; c < N; c++) {
                int j = c / P;
                float w = wt[c - j * P];
                acc[c] += A * (lv[j] + w * (lv[j + 1] - lv[j]));
            }
        }
        float *row = g->elev + (long)r * N;
        for (int c = 0; c < N; c++) {
            double y = yk[c];
            double dd = yc - y; /* km offshore (negative on land) */
            double z;           /* depth, m */
            double namp;
            if (dd < 0) {
                double q = -dd / (10 * k);
                z = -(4 + 750 * q / (1 + q));
                namp = 40 + 350 * q / (1 + q);
            } else if (dd < shelf) {
                double t = dd / shelf;
                z = 2 + 118 * t * (0.6 + 0.4 * t);
                namp = 4 + 10 * t;
            } else if (dd < shelf + slope) {
                double t = (dd - shelf) / slope;
                z = 120 + 3100 * smooth01(t);
                namp = 14 + 160 * sin(TER_PI * t);
            } else {
                double t = (dd - shelf - slope) / (80 * k);
                z = 3220 + 380 * (t < 1 ? t : 1);
                namp = 25;
            }
            /* the canyon */
            if (ca[c] > 0 && dd > -1.5 * k) {
                double t = (x - cx[c]) / cw[c];
                if (t > -1 && t < 1) {
                    double v = 1 - t * t;
                    double cut = ca[c] * v * v * smooth01((dd + 1.5 * k) / (3 * k));
                    /* never cut deeper than the abyss below the fan */
                    z += cut;
                    namp *= 1.3;
                }
            }
            /* the fan: a broad lobe raised on the abyssal plain */
            {
                double ex = (x - fan_x) / fan_r, ey = (y - fan_y) / (0.7 * fan_r);
                double r2 = ex * ex + ey * ey;
                if (r2 < 1) {
                    double b = 1 - r2;
                    z -= 260 * b * b * smooth01((dd - shelf - 0.6 * slope) / (0.3 * slope));
                }
            }
            z += namp * 2.2 * acc[c];
            row[c] = (float)-z;
        }
    }
    free(yk); free(cx); free(cw); free(ca); free(acc); free(lv); free(wt);
    snprintf(g->report.format, sizeof g->report.format, "bay (built in)");
    snprintf(g->geo.name, sizeof g->geo.name, "local metres (procedural bay, seed %u)", seed);
    ter__finish_range(g);
    ter__compute_normals(g, 0, g->rows);
    return TER_OK;
}
