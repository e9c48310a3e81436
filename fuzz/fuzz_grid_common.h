/* SPDX-License-Identifier: MIT
 * fuzz_grid_common.h: what a loaded grid must be, whatever the file. */
#ifndef AUVSIM_FUZZ_GRID_COMMON_H
#define AUVSIM_FUZZ_GRID_COMMON_H

#include "fuzz_common.h"
#include "ter.h"

#include <math.h>

/* A load either fails with a one-line message naming the file and no grid,
 * or gives a grid within the limits of ter.h (elevations within
 * TER_MAX_ELEVATION), finite everywhere. */
static inline void fuzz_check_load(ter_status s, ter_grid *g, const ter_error *e, const char *path)
{
    if (s != TER_OK) {
        FUZZ_CHECK(g->elev == NULL);
        FUZZ_CHECK(strchr(e->msg, '\n') == NULL);
        FUZZ_CHECK(strstr(e->msg, path) == e->msg ||
                   (strstr(e->msg, fuzz_dir()) == e->msg)); /* a sidecar's name */
        return;
    }
    FUZZ_CHECK(g->cols >= 2 && g->rows >= 2 && g->cols <= TER_MAX_SIDE &&
               g->rows <= TER_MAX_SIDE);
    FUZZ_CHECK(isfinite(g->dx) && isfinite(g->dy) && g->dx >= TER_MIN_SPACING &&
               g->dy >= TER_MIN_SPACING && g->dx <= TER_MAX_SPACING && g->dy <= TER_MAX_SPACING);
    FUZZ_CHECK(isfinite(g->x0) && isfinite(g->y0));
    if (g->geo.crs != TER_CRS_NONE) {
        FUZZ_CHECK(isfinite(g->geo.east0) && isfinite(g->geo.north0));
        FUZZ_CHECK(g->geo.step_e > 0 && g->geo.step_n > 0);
        if (g->geo.crs == TER_CRS_GEOGRAPHIC)
            FUZZ_CHECK(g->geo.north0 >= -90 &&
                       g->geo.north0 + (g->rows - 1) * g->geo.step_n <= 90);
    }
    const long n = (long)g->cols * g->rows;
    for (long i = 0; i < n; i++)
        FUZZ_CHECK(isfinite(g->elev[i]) && fabsf(g->elev[i]) <= TER_MAX_ELEVATION);
    FUZZ_CHECK(g->emin <= g->emax);
    FUZZ_CHECK(isfinite(ter_depth(g, 0, 0)));
    ter_grid_free(g);
}

#endif
