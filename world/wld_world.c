/* SPDX-License-Identifier: MIT
 * Worlds by name: see wld.h. */
#include "wld.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

dyn_material wld_material(double depth, const double n[3])
{
    const double nz = fabs(n[2]) > 1e-9 ? fabs(n[2]) : 1e-9;
    const double slope = sqrt(n[0] * n[0] + n[1] * n[1]) / nz;
    if (slope > 0.25 || depth < 0)
        return DYN_MAT_ROCK;
    if (depth < 150)
        return DYN_MAT_SAND;
    return DYN_MAT_SILT;
}

/* wld_floor's answer from the grid's bilinear depth d and normal n. */
static int floor_answer(double d, const float n[3], double *depth, double normal[3],
                        int *material)
{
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
    *material = (int)wld_material(d, normal);
    return 1;
}

int wld_floor(void *ctx, double x, double y, double *depth, double normal[3],
                    int *material)
{
    const wld_world *w = ctx;
    float n[3];
    /* the pager's cells give the grid's numbers bit for bit (docs/terrain.md) */
    const double d = w->pager ? ter_pager_depth_normal(w->pager, x, y, n)
                              : ter_depth_normal(&w->grid, x, y, n);
    return floor_answer(d, n, depth, normal, material);
}

_Static_assert(sizeof(ter_cell) <= sizeof(((dyn_floor_cache *)0)->data),
               "a grid cell fits the dynamics' floor cache");

int wld_floor_cached(void *ctx, dyn_floor_cache *cache, double x, double y, double *depth,
                     double normal[3], int *material)
{
    /* The world's grid, also when a pager serves it: the pager's cells are
     * copies of it (load_world_cell), so both give the same bits. */
    const wld_world *w = ctx;
    if (w->tiles) /* no grid in memory: the pager's cells */
        return wld_floor(ctx, x, y, depth, normal, material);
    double fr, fc;
    int row, col;
    ter_cell cell;
    ter_cell_coords(&w->grid, x, y, &fr, &fc, &row, &col);
    if (cache->valid)
        memcpy(&cell, cache->data, sizeof cell);
    if (!cache->valid || cell.row != row || cell.col != col) {
        ter_cell_read(&w->grid, row, col, &cell);
        memcpy(cache->data, &cell, sizeof cell);
        cache->valid = 1;
    }
    float n[3];
    const double d = ter_cell_depth_normal(&cell, fr, fc, n);
    return floor_answer(d, n, depth, normal, material);
}

double wld_floor_shallowest(void *ctx, double xmin, double ymin, double xmax, double ymax)
{
    const wld_world *w = ctx;
    if (w->tiles)
        return ter_tiles_shallow_box(w->tiles, xmin, ymin, xmax, ymax);
    return ter_shallow_box(&w->shallow, xmin, ymin, xmax, ymax);
}

const char *wld_names(void) { return "open, sea, pool, bay, terrain:FILE, tiles:DIR"; }

/* The pager's loader (its thread): cell (ci, cj) of the world's grid, posts,
 * normals and flags copied; posts beyond a partial last cell repeat the
 * grid's edge (floor reads clamp before them; the window shows them). */
static int load_world_cell(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    const ter_grid *g = user;
    const int n = WLD_CELL_POSTS;
    if (ter_grid_create(out, n, n, g->dx, g->dy) != TER_OK) {
        snprintf(err->msg, sizeof err->msg, "out of memory for a %d x %d cell", n, n);
        return 1;
    }
    for (int r = 0; r < n; r++) {
        long sr = (long)ci * (n - 1) + r;
        sr = sr < g->rows ? sr : g->rows - 1;
        for (int c = 0; c < n; c++) {
            long sc = (long)cj * (n - 1) + c;
            sc = sc < g->cols ? sc : g->cols - 1;
            long i = sr * g->cols + sc, o = (long)r * n + c;
            out->elev[o] = g->elev[i];
            out->nrm[2 * o] = g->nrm[2 * i];
            out->nrm[2 * o + 1] = g->nrm[2 * i + 1];
            out->flags[o] = g->flags[i];
        }
    }
    out->x0 = g->x0 + (double)ci * (n - 1) * g->dy;
    out->y0 = g->y0 + (double)cj * (n - 1) * g->dx;
    out->emin = g->emin;
    out->emax = g->emax;
    return 0;
}

double wld_depth(const wld_world *w, double x, double y)
{
    if (!w->has_grid)
        return NAN;
    if (!w->tiles) /* the whole grid is in memory: the pager's cells are copies of it */
        return ter_depth(&w->grid, x, y);
    const ter_grid *g = &w->grid;
    const double fr = (x - g->x0) / g->dy, fc = (y - g->y0) / g->dx;
    if (!(fr >= 0 && fc >= 0 && fr <= g->rows - 1 && fc <= g->cols - 1))
        return NAN; /* as ter_depth: outside the grid */
    double d, n[3];
    int mat;
    return wld_floor((void *)w, x, y, &d, n, &mat) ? d : NAN;
}

double wld_depth_now(const wld_world *w, double x, double y)
{
    if (!w->has_grid)
        return NAN;
    if (!w->tiles)
        return ter_depth(&w->grid, x, y);
    const ter_grid *g = &w->grid;
    const double fr = (x - g->x0) / g->dy, fc = (y - g->y0) / g->dx;
    if (!(fr >= 0 && fc >= 0 && fr <= g->rows - 1 && fc <= g->cols - 1))
        return NAN;
    float n[3];
    return ter_pager_depth_peek(w->pager, x, y, n);
}

static int open_pager(wld_world *w, char *msg, size_t size)
{
    const ter_grid *g = &w->grid;
    const int n = WLD_CELL_POSTS;
    ter_pager_desc d;
    memset(&d, 0, sizeof d);
    d.cell_posts = n;
    d.cells_north = (g->rows - 2) / (n - 1) + 1;
    d.cells_east = (g->cols - 2) / (n - 1) + 1;
    d.dx = g->dx;
    d.dy = g->dy;
    d.x0 = g->x0;
    d.y0 = g->y0;
    d.load = w->tiles ? ter_tiles_load_cell : load_world_cell;
    d.user = w->tiles ? (void *)w->tiles : (void *)&w->grid;
    d.max_cells = WLD_PAGER_CELLS;
    d.absent_depth = -(double)g->emax; /* outside the grid: its shallowest */
    d.horizon_m = 256 * g->dx;
    d.posts_north = g->rows;
    d.posts_east = g->cols;
    ter_error err;
    w->pager = ter_pager_create(&d, &err);
    if (!w->pager) {
        snprintf(msg, size, "%s: %s", w->name, err.msg);
        return 1;
    }
    return 0;
}

void wld_look_ahead(const wld_world *w, const dyn_state *s, int count, double lead_s)
{
    if (!w->pager)
        return;
    /* Half the budget for the whole fleet, the first vehicles first: a
     * fleet spread over more cells than that pages on its misses, rather
     * than the look-ahead dropping one vehicle's cells for another's. */
    int left = WLD_PAGER_CELLS / 2;
    for (int i = 0; i < count && left > 0; i++) {
        /* the track over the ground: the body's velocity through the water
         * rotated into NED, plus the constant current */
        double R[3][3];
        dyn_state_rotation(&s[i], R);
        const double *nu = s[i].nu;
        const double vn = R[0][0] * nu[0] + R[0][1] * nu[1] + R[0][2] * nu[2] + w->env.current[0];
        const double ve = R[1][0] * nu[0] + R[1][1] * nu[1] + R[1][2] * nu[2] + w->env.current[1];
        left -= ter_pager_prefetch(w->pager, s[i].pos[0], s[i].pos[1], vn, ve, lead_s, left);
    }
}

int wld_pager_report(const wld_world *w, char *buf, size_t size)
{
    if (!w->pager)
        return 0;
    const ter_pager_stats st = ter_pager_get_stats(w->pager);
    int n = snprintf(buf, size,
                     "%s: terrain pager: %d cells loaded (%ld queued ahead of the vehicle, %d "
                     "failed), %d dropped, %d resident of %d; %ld floor reads found their cell "
                     "absent and waited for it (misses)",
                     w->name, st.loads_done, st.prefetched, st.loads_failed, st.evictions,
                     st.resident, WLD_PAGER_CELLS, st.reader_waits);
    if (w->tiles && n > 0 && (size_t)n < size)
        n += snprintf(buf + n, size - (size_t)n,
                      "; memory: %.1f MB of cells%s now, budget %.1f MB, plus the "
                      "index %.1f KB (cells read from the files one by one)",
                      st.resident_bytes / 1e6,
                      st.windows_allocated ? " and windows"
                                           : " (no windows: made for the first mesh window)",
                      st.budget_bytes / 1e6,
                      ter_tiles_index_bytes(w->tiles) / 1e3);
    if (n > 0 && (size_t)n < size) {
        char e[256];
        ter_pager_error(w->pager, e, sizeof e);
        if (e[0])
            snprintf(buf + n, size - (size_t)n, "; last failed %s", e);
    }
    return 1;
}

static int looks_like_path(const char *name)
{
    return strchr(name, '/') != NULL || strchr(name, '.') != NULL;
}

static int is_dir(const char *name)
{
    struct stat st;
    return stat(name, &st) == 0 && S_ISDIR(st.st_mode);
}

static void close_floor(wld_world *w)
{
    ter_pager_destroy(w->pager); /* its readers (the dynamics) have stopped */
    w->pager = NULL;
    if (w->tiles) { /* the grid is its header: no posts */
        ter_tiles_close(w->tiles);
        w->tiles = NULL;
        memset(&w->grid, 0, sizeof w->grid);
    } else if (w->has_grid) {
        ter_shallow_free(&w->shallow);
        ter_grid_free(&w->grid);
    }
    w->has_grid = 0;
}

static int open_floor(wld_world *w, const char *name, const wld_options *opt, char *msg,
                      size_t size)
{
    ter_error err;
    ter_status ts;
    const char *dir = strncmp(name, "tiles:", 6) == 0 ? name + 6 : (is_dir(name) ? name : NULL);
    if (dir) {
        ter_mosaic_report rep;
        ts = ter_tiles_open(&w->tiles, dir, WLD_CELL_POSTS, &w->grid, &rep, &err);
        if (ts == TER_OK && rep.failed_count > 0) {
            int n = snprintf(w->warning, sizeof w->warning,
                             "%s: warning: %d of %d cells could not be read and are gaps "
                             "(filled as voids):",
                             name, rep.failed_count, rep.cell_count);
            for (int i = 0; i < rep.cell_count && n > 0 && (size_t)n < sizeof w->warning; i++)
                if (rep.cells[i].failed)
                    n += snprintf(w->warning + n, sizeof w->warning - (size_t)n, " %s (%s)",
                                  rep.cells[i].file, rep.cells[i].error);
        }
        if (ts == TER_OK)
            ter_mosaic_report_free(&rep);
    } else if (strcmp(name, "bay") == 0 && opt && opt->bay_posts > 0) {
        ter_bay_desc bd = ter_bay_default();
        bd.posts = opt->bay_posts;
        ts = ter_bay_generate(&w->grid, &bd);
        if (ts != TER_OK)
            snprintf(err.msg, sizeof err.msg, "bay: cannot generate %d posts", opt->bay_posts);
    } else {
        ts = ter_world(&w->grid, name, &err);
    }
    if (ts != TER_OK) {
        snprintf(msg, size, "%s", err.msg);
        return 1;
    }
    w->has_grid = 1;
    w->kind = WLD_FLOOR;
    if (w->tiles) /* its summaries come with the index */
        return open_pager(w, msg, size) != 0 ? (close_floor(w), 1) : 0;
    /* The broad phase's summary of the grid, built once here. */
    if (ter_shallow_build(&w->shallow, &w->grid) != TER_OK) {
        snprintf(msg, size, "%s: out of memory for the floor's pyramid", name);
        ter_grid_free(&w->grid);
        w->has_grid = 0;
        return 1;
    }
    /* The bay and mosaics are served as cells through the pager, the path
     * a world of many cells takes. */
    if ((strcmp(name, "bay") == 0 || strcmp(w->grid.report.format, "mosaic") == 0) &&
        open_pager(w, msg, size) != 0) {
        ter_shallow_free(&w->shallow);
        ter_grid_free(&w->grid);
        w->has_grid = 0;
        return 1;
    }
    return 0;
}

int wld_check_name(const char *name, char *msg, size_t size)
{
    static const char *const builtin[] = {"open", "sea", "pool", "bay"};
    for (size_t i = 0; i < sizeof builtin / sizeof builtin[0]; i++)
        if (strcmp(name, builtin[i]) == 0)
            return 0;
    const int terrain = strncmp(name, "terrain:", 8) == 0, tiles = strncmp(name, "tiles:", 6) == 0;
    if ((terrain && name[8] == '\0') || (tiles && name[6] == '\0')) {
        snprintf(msg, size, "world '%s' names no file or directory (terrain:FILE, tiles:DIR)", name);
        return 2;
    }
    if (terrain || tiles || looks_like_path(name))
        return 0;
    snprintf(msg, size, "unknown world '%s' (%s)", name, wld_names());
    return 2;
}

int wld_open(wld_world *w, const char *name, const dyn_vehicle *v, const wld_options *opt,
             char *msg, size_t size)
{
    memset(w, 0, sizeof *w);
    if (!name)
        name = "open";
    snprintf(w->name, sizeof w->name, "%s", name);
    if (strcmp(name, "open") == 0) {
        w->kind = WLD_OPEN;
        dyn_env_world(&w->env, v, 0, 0, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "sea") == 0) {
        w->kind = WLD_SEA;
        dyn_env_world(&w->env, v, 1, 0, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "pool") == 0) {
        w->kind = WLD_POOL;
        dyn_env_world(&w->env, v, 1, 1, NULL, NULL);
        return 0;
    }
    if (strcmp(name, "bay") == 0 || strncmp(name, "terrain:", 8) == 0 ||
        strncmp(name, "tiles:", 6) == 0 || looks_like_path(name)) {
        if ((strncmp(name, "terrain:", 8) == 0 && name[8] == '\0') ||
            (strncmp(name, "tiles:", 6) == 0 && name[6] == '\0')) {
            snprintf(msg, size, "world '%s' names no file or directory (terrain:FILE, tiles:DIR)",
                     name);
            return 2;
        }
        int rc = open_floor(w, name, opt, msg, size);
        if (rc != 0)
            return rc;
        dyn_env_world(&w->env, v, 1, 0, wld_floor, w);
        w->env.floor_shallowest = wld_floor_shallowest;
        w->env.floor_cached = wld_floor_cached;
        return 0;
    }
    snprintf(msg, size, "unknown world '%s' (%s)", name, wld_names());
    return 2;
}

void wld_close(wld_world *w) { close_floor(w); }
