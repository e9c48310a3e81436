/* SPDX-License-Identifier: MIT
 * Worlds by name: see cli_world.h. */
#include "cli_world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

dyn_material cli_world_material(double depth, const double n[3])
{
    const double nz = fabs(n[2]) > 1e-9 ? fabs(n[2]) : 1e-9;
    const double slope = sqrt(n[0] * n[0] + n[1] * n[1]) / nz;
    if (slope > 0.25 || depth < 0)
        return DYN_MAT_ROCK;
    if (depth < 150)
        return DYN_MAT_SAND;
    return DYN_MAT_SILT;
}

int cli_world_floor(void *ctx, double x, double y, double *depth, double normal[3],
                    int *material)
{
    const cli_world *w = ctx;
    float n[3];
    const double d = ter_depth_normal(&w->grid, x, y, n);
    if (!isfinite(d))
        return 0;
    *depth = d;
    normal[0] = n[0];
    normal[1] = n[1];
    normal[2] = n[2];
    const double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(len > 0)) {
        normal[0] = normal[1] = 0;
        normal[2] = -1;
    } else {
        for (int k = 0; k < 3; k++)
            normal[k] /= len;
    }
    if (normal[2] > 0) /* the floor's normal points up (negative z) */
        for (int k = 0; k < 3; k++)
            normal[k] = -normal[k];
    *material = (int)cli_world_material(d, normal);
    return 1;
}

int cli_world_open(cli_world *w, const char *name, const dyn_vehicle *v, char *msg, size_t size)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "%s", name ? name : "open");
    if (!name || strcmp(name, "open") == 0) {
        w->kind = CLI_WORLD_OPEN;
        dyn_env_world(&w->env, v, 0, 0, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "sea") == 0) {
        w->kind = CLI_WORLD_SEA;
        dyn_env_world(&w->env, v, 1, 0, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "pool") == 0) {
        w->kind = CLI_WORLD_POOL;
        dyn_env_world(&w->env, v, 1, 1, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "bay") == 0 || strncmp(name, "terrain:", 8) == 0) {
        ter_error err;
        if (ter_world(&w->grid, name, &err) != TER_OK) {
            snprintf(msg, size, "%s", err.msg);
            return 1;
        }
        w->has_grid = 1;
        w->kind = CLI_WORLD_FLOOR;
        dyn_env_world(&w->env, v, 1, 0, cli_world_floor, w);
        return 0;
    }
    snprintf(msg, size, "unknown world '%s' (open, sea, pool, bay, terrain:FILE)", name);
    return 2;
}

void cli_world_close(cli_world *w)
{
    if (w->has_grid)
        ter_grid_free(&w->grid);
    w->has_grid = 0;
}
