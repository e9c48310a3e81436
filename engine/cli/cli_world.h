/* SPDX-License-Identifier: MIT
 * Worlds by name for `auvsim run` and `auvsim stress` (interfaces.md): open,
 * sea, pool, bay, terrain:FILE, as a dyn_env the dynamics steps in. The sea
 * floor of bay and terrain:FILE is a ter_grid behind the dynamics' floor
 * callback, with a material map (cli_world_material). */
#ifndef AUVSIM_CLI_WORLD_H
#define AUVSIM_CLI_WORLD_H

#include "dyn.h"
#include "ter.h"

#include <stddef.h>

typedef enum cli_world_kind { CLI_WORLD_OPEN, CLI_WORLD_SEA, CLI_WORLD_POOL, CLI_WORLD_FLOOR } cli_world_kind;

typedef struct cli_world {
    cli_world_kind kind;
    char name[256];
    int has_grid;
    ter_grid grid; /* bay and terrain:FILE; read-only once loaded */
    dyn_env env;   /* env.floor_ctx points at this struct: do not move it */
} cli_world;

/* Returns 0; 2 for an unknown world name; 1 when a terrain file cannot be
 * loaded. msg gets the reason. */
int cli_world_open(cli_world *w, const char *name, const dyn_vehicle *v, char *msg, size_t size);
void cli_world_close(cli_world *w);

/* The material map of a sea floor, a deterministic function of the floor
 * at a point (docs/constraints.md): rock where the slope exceeds 0.25
 * (canyon walls, scarps) or the floor is above the surface (the coast);
 * sand on the shelf shallower than 150 m; silt deeper. */
dyn_material cli_world_material(double depth, const double normal[3]);

/* The dyn_floor_fn of a cli_world with a grid (ctx = the cli_world). */
int cli_world_floor(void *ctx, double x, double y, double *depth, double normal[3],
                    int *material);

#endif
