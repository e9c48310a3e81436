/* SPDX-License-Identifier: MIT
 * The shallowest floor within a box (ter.h, ter_shallow_*): a pyramid of
 * per-block least post depths, built once per grid, so that a broad phase
 * (the dynamics' contacts, through the world's floor callback) can tell in a
 * few reads that no floor is within a vehicle's reach.
 *
 * Why it is conservative: ter_depth_normal() clamps (x, y) to the grid, picks
 * the cell floor(fr), floor(fc) (clamped to the last cell) and blends that
 * cell's four posts bilinearly, so its depth is never shallower than the
 * cell's shallowest post (up to the blend's rounding, ~1e-15 relative, which
 * the callers' margins cover). fr = (x - x0) / dy is monotone in x, so every
 * point of a box lands in a cell between the cells of its corners. */
#include "ter.h"
#include "ter_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Boxes spanning at most this many cells a side read the posts directly
 * (at most (SMALL + 1)^2 = 25 posts); the pyramid starts at 4 x 4 cells. */
#define SMALL_SPAN 4
#define FIRST_SHIFT 2 /* stored level 0 has blocks of 1 << 2 cells a side */

static float posts_min_depth(const ter_grid *g, int r0, int r1, int c0, int c1)
{
    /* Posts r0..r1, c0..c1 (inclusive, clamped by the caller). */
    float emax = -INFINITY;
    for (int r = r0; r <= r1; r++) {
        const float *row = g->elev + (long)r * g->cols;
        for (int c = c0; c <= c1; c++)
            emax = row[c] > emax ? row[c] : emax;
    }
    return -emax;
}

void ter_shallow_free(ter_shallow *p)
{
    for (int k = 0; k < TER_SHALLOW_LEVELS; k++)
        free(p->min_depth[k]);
    memset(p, 0, sizeof *p);
}

ter_status ter_shallow_build(ter_shallow *p, const ter_grid *g)
{
    memset(p, 0, sizeof *p);
    p->g = g;
    const int cr = g->rows - 1, cc = g->cols - 1; /* cells */
    int k = 0;
    for (;; k++) {
        if (k >= TER_SHALLOW_LEVELS) {
            ter_shallow_free(p);
            return TER_ERR_ARG;
        }
        const int shift = k + FIRST_SHIFT;
        const int nr = ((cr - 1) >> shift) + 1, nc = ((cc - 1) >> shift) + 1;
        float *m = malloc((size_t)nr * (size_t)nc * sizeof *m);
        if (!m) {
            ter_shallow_free(p);
            return TER_ERR_NOMEM;
        }
        p->min_depth[k] = m;
        p->rows[k] = nr;
        p->cols[k] = nc;
        p->levels = k + 1;
        for (int i = 0; i < nr; i++)
            for (int j = 0; j < nc; j++) {
                float d;
                if (k == 0) {
                    /* The block's cells and the posts around them. */
                    const int r0 = i << shift, c0 = j << shift;
                    int r1 = r0 + (1 << shift), c1 = c0 + (1 << shift);
                    r1 = r1 > g->rows - 1 ? g->rows - 1 : r1;
                    c1 = c1 > g->cols - 1 ? g->cols - 1 : c1;
                    d = posts_min_depth(g, r0, r1, c0, c1);
                } else {
                    const float *f = p->min_depth[k - 1];
                    const int fr = p->rows[k - 1], fc = p->cols[k - 1];
                    d = INFINITY;
                    for (int a = 2 * i; a <= 2 * i + 1 && a < fr; a++)
                        for (int b = 2 * j; b <= 2 * j + 1 && b < fc; b++)
                            d = f[(long)a * fc + b] < d ? f[(long)a * fc + b] : d;
                }
                m[(long)i * nc + j] = d;
            }
        if (nr == 1 && nc == 1)
            break;
    }
    return TER_OK;
}

double ter_shallow_box(const ter_shallow *p, double xmin, double ymin, double xmax,
                       double ymax)
{
    const ter_grid *g = p->g;
    if (!(isfinite(xmin) && isfinite(ymin) && isfinite(xmax) && isfinite(ymax)) || !g)
        return -INFINITY;
    int r0 = ter__quad_of((xmin - g->x0) / g->dy, g->rows);
    int r1 = ter__quad_of((xmax - g->x0) / g->dy, g->rows);
    int c0 = ter__quad_of((ymin - g->y0) / g->dx, g->cols);
    int c1 = ter__quad_of((ymax - g->y0) / g->dx, g->cols);
    if (r1 < r0) {
        const int t = r0;
        r0 = r1;
        r1 = t;
    }
    if (c1 < c0) {
        const int t = c0;
        c0 = c1;
        c1 = t;
    }
    if (r1 - r0 < SMALL_SPAN && c1 - c0 < SMALL_SPAN)
        return posts_min_depth(g, r0, r1 + 1, c0, c1 + 1);
    /* The finest level whose blocks cover the box two by two at most. */
    int k = 0;
    while (k + 1 < p->levels && (((r1 >> (k + FIRST_SHIFT)) - (r0 >> (k + FIRST_SHIFT))) > 1 ||
                                 ((c1 >> (k + FIRST_SHIFT)) - (c0 >> (k + FIRST_SHIFT))) > 1))
        k++;
    const int shift = k + FIRST_SHIFT;
    const float *m = p->min_depth[k];
    const int nc = p->cols[k];
    float d = INFINITY;
    for (int a = r0 >> shift; a <= r1 >> shift; a++)
        for (int b = c0 >> shift; b <= c1 >> shift; b++)
            d = m[(long)a * nc + b] < d ? m[(long)a * nc + b] : d;
    return d;
}
