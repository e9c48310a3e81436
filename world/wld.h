/* SPDX-License-Identifier: MIT
 * world: the worlds a vehicle flies in, by name (docs/interfaces.md): open,
 * sea, pool, bay, terrain:FILE (or a path), as a dyn_env the dynamics steps
 * in. The sea floor of bay and terrain:FILE is a ter_grid behind the
 * dynamics' floor callback, with a material map (wld_material). Used by the
 * program, the window and the tests alike, so that every path flies the same
 * physics. No threads, no graphics. */
#ifndef AUVSIM_WLD_H
#define AUVSIM_WLD_H

#include "dyn.h"
#include "ter.h"

#include <stddef.h>

typedef enum wld_kind { WLD_OPEN, WLD_SEA, WLD_POOL, WLD_FLOOR } wld_kind;

typedef struct wld_world {
    wld_kind kind;
    char name[256];
    int has_grid;
    ter_grid grid; /* bay and terrain:FILE; read-only once loaded */
    ter_shallow shallow; /* the grid's shallowest-floor pyramid (the contacts' broad phase) */
    dyn_env env;   /* env.floor_ctx points at this struct: do not move it */
    char warning[512]; /* "" or what the caller should tell the user (a mosaic's failed cells) */
    /* bay and tiles:DIR: the grid served as cells of WLD_CELL_POSTS posts
     * through the terrain pager (docs/terrain.md, "Paging"); the floor
     * (wld_floor) reads the cells, the window's terrain thread drives it. */
    ter_pager *pager;
    /* tiles:DIR (and a directory): the files' index, the pager's source.
     * grid is then only the mosaic's header (size, spacing, placement,
     * georeference, range; no posts): query the floor with wld_depth or
     * wld_floor, never ter_depth(&grid). */
    ter_tiles *tiles;
} wld_world;

/* The cells a world's pager serves: 513 posts (512 steps) a side, so that
 * a 3 x 3 window (1537 posts) holds a VTRA horizon of up to 512 posts; at
 * most WLD_PAGER_CELLS resident (24 x 513^2 x 9 bytes = 57 MB), plus
 * TER_PAGER_RETIRED dropped ones and the flat one (12 MB) and two windows
 * (2 x 1537^2 x 9 bytes = 43 MB): 111.2 MB whatever the world's size (a
 * tiles:DIR world adds its index, ter_tiles_index_bytes). */
#define WLD_CELL_POSTS 513
#define WLD_PAGER_CELLS 24

/* How a world is built; zero (or NULL) for the defaults. */
typedef struct wld_options {
    int bay_posts; /* > 0: the built-in bay at this many posts a side (tests, quick runs) */
} wld_options;

/* The world names, for messages: "open, sea, pool, bay, terrain:FILE,
 * tiles:DIR". */
const char *wld_names(void);

/* Returns 0; 2 for an unknown world name (a usage error: msg names the
 * worlds); 1 when a terrain file cannot be loaded (msg is "file: reason").
 * A name that is none of the built-in ones is a file only when it is
 * "terrain:FILE" or looks like a path (has a '/' or a '.'). */
int wld_open(wld_world *w, const char *name, const dyn_vehicle *v, const wld_options *opt,
             char *msg, size_t size);
void wld_close(wld_world *w);
/* What wld_open says of a name before opening anything: 0 for a world it
 * knows or a file name (terrain:FILE, or a '/' or '.'), 2 with msg naming
 * the worlds otherwise (the usage error of a mistyped name). */
int wld_check_name(const char *name, char *msg, size_t size);

/* The batch look-ahead (bay, tiles:DIR; docs/terrain.md, "Paging"): the
 * pager queues the cells within its horizon of each vehicle's track over the
 * next lead_s seconds (its ground velocity from the state and the constant
 * current). Call between steps (any thread; never blocks on a load); a
 * no-op without a pager. Results never depend on it: a floor read whose
 * cell is absent waits for the pager to load it. */
void wld_look_ahead(const wld_world *w, const dyn_state *s, int count, double lead_s);
/* The floor's depth at (x, y) as the dynamics sees it, NAN outside the grid
 * or for a world without a floor: ter_depth on the grid where it is whole
 * in memory (bay, terrain:FILE: the same bits as its cells), the pager's
 * cells for tiles:DIR. Any thread; for tiles:DIR it may wait for the pager
 * to load a cell that is not resident (a point far from the vehicle). */
double wld_depth(const wld_world *w, double x, double y);
/* wld_depth for the render thread: never waits for a cell's load. The
 * same number where the world's floor is in memory (every world but
 * tiles:DIR, and a tiles cell that is resident), NAN where a tiles cell is
 * not resident (ter_pager_depth_peek). */
double wld_depth_now(const wld_world *w, double x, double y);
/* The pager's counts for --verbose: 1 with buf filled, 0 without a pager. */
int wld_pager_report(const wld_world *w, char *buf, size_t size);
/* The look-ahead's cadence and reach in steps and seconds of simulated
 * time: every WLD_LOOK_AHEAD_STEPS steps, WLD_LOOK_AHEAD_S seconds ahead. */
#define WLD_LOOK_AHEAD_STEPS 50
#define WLD_LOOK_AHEAD_S 120.0

/* The material map of a sea floor, a deterministic function of the floor
 * at a point (docs/constraints.md): rock where the slope exceeds 0.25
 * (canyon walls, scarps) or the floor is above the surface (the coast);
 * sand on the shelf shallower than 150 m; silt deeper. */
dyn_material wld_material(double depth, const double normal[3]);

/* The dyn_floor_fn of a wld_world with a grid (ctx = the wld_world). */
int wld_floor(void *ctx, double x, double y, double *depth, double normal[3], int *material);
/* Its dyn_floor_cached_fn: the same answers, the grid cell read once and
 * kept in the cache while the queries stay in it (ter_cell_*). */
int wld_floor_cached(void *ctx, dyn_floor_cache *cache, double x, double y, double *depth,
                     double normal[3], int *material);
/* Its dyn_floor_bound_fn: the shallowest floor wld_floor gives within the
 * box, from the grid's pyramid (ter_shallow_box). */
double wld_floor_shallowest(void *ctx, double xmin, double ymin, double xmax, double ymax);

#endif
