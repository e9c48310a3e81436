/* SPDX-License-Identifier: MIT
 * auvsim terrain: `terrain info F` and `terrain mesh ...` (interfaces.md). */
#include "cli_util.h"
#include "ter.h"
#include "fio.h"
#include "wld.h"

#include <errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char *crs_name(ter_crs c)
{
    return c == TER_CRS_GEOGRAPHIC ? "geographic" : (c == TER_CRS_PROJECTED ? "projected" : "none");
}

static int load_world(const char *name, ter_grid *g, double *secs)
{
    ter_error e;
    memset(&e, 0, sizeof e);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (ter_world(g, name, &e) != TER_OK) {
        fprintf(stderr, "%s\n", e.msg[0] ? e.msg : name);
        return CLI_BAD_INPUT;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (secs)
        *secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    return CLI_OK;
}

/* "tiles:DIR", or a directory named as it is: a mosaic of cells. */
static const char *mosaic_dir(const char *name)
{
    if (strncmp(name, "tiles:", 6) == 0)
        return name + 6;
    struct stat st;
    return stat(name, &st) == 0 && S_ISDIR(st.st_mode) ? name : NULL;
}

static void print_mosaic(const ter_mosaic_report *m)
{
    printf("mosaic: %d cells (%d reprojected, %d failed), %d sidecar files skipped, in %s\n",
           m->cell_count, m->reprojected_count, m->failed_count, m->skipped_files, m->crs);
    printf("  %-48s %-8s %9s %11s  %s\n", "cell", "format", "posts", "at (c, r)", "placed");
    for (int i = 0; i < m->cell_count; i++) {
        const ter_mosaic_cell *c = &m->cells[i];
        if (c->failed) {
            printf("  %-48s %-8s %9s %11s  FAILED: %s\n", c->file, c->format[0] ? c->format : "-",
                   "-", "-", c->error);
            continue;
        }
        char posts[32], at[32];
        snprintf(posts, sizeof posts, "%dx%d", c->cols, c->rows);
        snprintf(at, sizeof at, "%d, %d", c->col0, c->row0);
        printf("  %-48s %-8s %9s %11s  %s\n", c->file, c->format, posts, at,
               c->reprojected ? "reprojected (bilinear) from its own CRS or lattice"
                              : "post for post");
    }
    printf("overlaps: %ld posts in %d cell pairs, largest difference %.3f m (the first cell by "
           "name kept)\n",
           m->overlap_posts, m->overlap_pairs, m->overlap_max_diff);
    printf("gaps: %ld posts covered by no cell (filled as voids)\n", m->gap_posts);
}

/* The memory budget the worlds page this mosaic within (docs/terrain.md,
 * "Paging"): the resident cells, the two windows, the flat cell and the
 * dropped cells a floor read may still hold, plus the index. */
static void print_paging(const ter_tiles *t)
{
    int north, east;
    const int n = ter_tiles_cells(t, &north, &east);
    const double cell = (double)n * n * 9, win = 2.0 * (3 * (n - 1) + 1) * (3 * (n - 1) + 1) * 9;
    printf("paging: %d x %d cells of %d posts, read from the files one by one by the pager's "
           "loader thread\n",
           north, east, n);
    printf("memory budget: %.1f MB (%d resident cells + %d dropped ones still being read + the "
           "flat cell, %.1f MB each; two windows, %.1f MB, made for the first mesh window: "
           "never in batch runs) + the index %.1f KB\n",
           ((WLD_PAGER_CELLS + TER_PAGER_RETIRED + 1) * cell + win) / 1e6, WLD_PAGER_CELLS,
           TER_PAGER_RETIRED, cell / 1e6, win / 1e6, ter_tiles_index_bytes(t) / 1e3);
}

static int cmd_info(int argc, char **argv)
{
    static const char *usage = "auvsim terrain info FILE|DIR|tiles:DIR|bay|flat";
    const char *pos[1];
    int npos = 0;
    int rc = cli_parse(argc, argv, 1, usage, NULL, 0, pos, 1, &npos);
    if (rc == -1)
        return CLI_OK;
    if (rc != 0)
        return rc;
    if (npos != 1) {
        fprintf(stderr, "auvsim terrain info: a FILE is required\n");
        cli_print_usage(stderr, usage, NULL, 0);
        return CLI_USAGE;
    }
    ter_grid g;
    double secs = 0;
    ter_mosaic_report mr;
    memset(&mr, 0, sizeof mr);
    ter_tiles *tiles = NULL;
    const char *dir = mosaic_dir(pos[0]);
    if (dir) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        ter_error e;
        /* the index the worlds page from (the files read a cell at a time;
         * the mosaic is never assembled) */
        if (ter_tiles_open(&tiles, dir, WLD_CELL_POSTS, &g, &mr, &e) != TER_OK) {
            fprintf(stderr, "%s\n", e.msg);
            return CLI_BAD_INPUT;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    } else if ((rc = load_world(pos[0], &g, &secs)) != CLI_OK) {
        return rc;
    }
    const ter_report *r = &g.report;
    printf("file: %s\n", pos[0]);
    printf("format: %s\n", r->format);
    printf("grid: %d x %d posts (cols east x rows north)\n", g.cols, g.rows);
    printf("spacing: %.3f m east x %.3f m north\n", g.dx, g.dy);
    printf("extent: %.1f m north x %.1f m east, centred on the world origin\n",
           (g.rows - 1) * g.dy, (g.cols - 1) * g.dx);
    printf("georeference: %s (%s)\n", crs_name(g.geo.crs), g.geo.name);
    if (g.geo.crs != TER_CRS_NONE) {
        printf("  SW post: %.9g, %.9g; step %.9g x %.9g (east x north, CRS units)\n",
               g.geo.east0, g.geo.north0, g.geo.step_e, g.geo.step_n);
        printf("  NE post: %.9g, %.9g\n", g.geo.east0 + (g.cols - 1) * g.geo.step_e,
               g.geo.north0 + (g.rows - 1) * g.geo.step_n);
    }
    printf("z range: elevation %.2f .. %.2f m (depth %.2f .. %.2f m)\n", g.emin, g.emax, -g.emax,
           -g.emin);
    if (r->has_nodata)
        printf("nodata value: %.9g\n", r->nodata);
    if (tiles)
        printf("voids: %ld found, filled by neighbour diffusion (as for one grid within %d posts "
               "of data%s)\n",
               r->voids_filled, TER_TILES_FILL_REACH,
               r->void_passes > TER_TILES_FILL_REACH ? "; farther ones from the coarse summary"
                                                     : "; none farther");
    else
        printf("voids: %ld found, filled by neighbour diffusion in %d passes\n", r->voids_filled,
               r->void_passes);
    printf("spikes: %ld replaced by their 7x7 median\n", r->spikes_fixed);
    printf("land: %ld posts above 0 m (%.1f%%)\n", r->land_posts,
           100.0 * r->land_posts / ((double)g.rows * g.cols));
    printf("rows: %s\n", r->flipped ? "stored north first, flipped to south first"
                                    : "stored south first (south-up), kept");
    if (dir) {
        print_mosaic(&mr);
        print_paging(tiles);
    }
    printf("load time: %.3f s\n", secs);
    ter_mosaic_report_free(&mr);
    if (tiles)
        ter_tiles_close(tiles); /* g is its header: no posts */
    else
        ter_grid_free(&g);
    return CLI_OK;
}

static int parse_xy(const char *t, double *x, double *y)
{
    char *end;
    *x = strtod(t, &end);
    if (end == t || *end != ',')
        return -1;
    const char *u = end + 1;
    *y = strtod(u, &end);
    if (end == u || *end || !isfinite(*x) || !isfinite(*y))
        return -1;
    return 0;
}

static int cmd_mesh(int argc, char **argv)
{
    static const char *usage =
        "auvsim terrain mesh --terrain W --horizon H --levels L [--max-res M] --at X,Y\n"
        "       [--heading DEG --fov DEG --cull] [--morph] [--obj F.obj]";
    const char *terrain = NULL, *horizon = NULL, *levels = NULL, *maxres = NULL, *at = NULL,
               *heading = NULL, *fov = NULL, *cull = NULL, *obj = NULL, *morph = NULL;
    const cli_flag flags[] = {
        {"--terrain", "W", &terrain, "bay, flat, terrain:FILE, a grid file or tiles:DIR"},
        {"--horizon", "H", &horizon, "horizon in posts, a power of two"},
        {"--levels", "L", &levels, "resolution levels"},
        {"--max-res", "M", &maxres, "finest step in posts: 1, 2, 4 ... (default 1)"},
        {"--at", "X,Y", &at, "observer, metres north and east of the terrain's centre"},
        {"--heading", "DEG", &heading, "view heading, degrees clockwise from north (default 0)"},
        {"--fov", "DEG", &fov, "horizontal field of view, degrees (default 90)"},
        {"--cull", NULL, &cull, "apply the heading-sector clip and the block frustum test"},
        {"--morph", NULL, &morph, "blend outer bands toward the coarser level (default off: z = data)"},
        {"--obj", "F", &obj, "write the mesh as Wavefront OBJ (world metres: north, east, depth)"},
    };
    const int nflags = (int)(sizeof flags / sizeof flags[0]);
    int npos = 0;
    const char *pos[1];
    int rc = cli_parse(argc, argv, 1, usage, flags, nflags, pos, 0, &npos);
    if (rc == -1)
        return CLI_OK;
    if (rc != 0)
        return rc;
    if (!terrain || !horizon || !levels || !at) {
        fprintf(stderr, "auvsim terrain mesh: --terrain, --horizon, --levels and --at are required\n");
        cli_print_usage(stderr, usage, flags, nflags);
        return CLI_USAGE;
    }
    long h, l, m = 1;
    double x, y, hd = 0, fv = 90;
    if (cli_int("--horizon", horizon, &h) || cli_int("--levels", levels, &l) ||
        (maxres && cli_int("--max-res", maxres, &m)) || (heading && cli_double("--heading", heading, &hd)) ||
        (fov && cli_double("--fov", fov, &fv)))
        return CLI_USAGE;
    if (parse_xy(at, &x, &y)) {
        fprintf(stderr, "auvsim terrain mesh: --at needs X,Y in metres, got '%s'\n", at);
        return CLI_USAGE;
    }
    ter_vtra_params p = ter_vtra_default();
    p.horizon = (int)h;
    p.levels = (int)l;
    p.max_res = (int)m;
    p.morph = morph != NULL;
    size_t nv, nt, nb;
    if (h > (1 << 20) || l > TER_MAX_LEVELS || m > (1 << 20) ||
        ter_vtra_capacity(&p, &nv, &nt, &nb) != TER_OK) {
        fprintf(stderr, "auvsim terrain mesh: horizon %ld, levels %ld, max-res %ld: the horizon and "
                        "max-res must be powers of two with horizon / (max-res 2^(levels-1)) >= 2 "
                        "and levels <= %d\n", h, l, m, TER_MAX_LEVELS);
        return CLI_USAGE;
    }
    /* g: the grid the mesh is built on; whole: the terrain it belongs to.
     * A mosaic is paged (docs/terrain.md "One mesh of a paged mosaic"): g is
     * only the region the mesh reads, made from its cells, posts (row0,
     * col0) on of the mosaic, with the observer (bx, by) and the camera
     * (cx, cy) in its frame. */
    ter_grid g, whole;
    ter_tiles *tiles = NULL;
    long row0 = 0, col0 = 0;
    double bx = x, by = y, cx = x, cy = y, floor_depth = NAN;
    const char *dir = mosaic_dir(terrain);
    if (dir) {
        ter_error e;
        memset(&e, 0, sizeof e);
        ter_tiles_region reg;
        if (ter_tiles_open(&tiles, dir, WLD_CELL_POSTS, &whole, NULL, &e) != TER_OK ||
            ter_tiles_mesh_region(tiles, &p, x, y, TER_MOSAIC_MAX_POSTS, &reg, &e) != TER_OK) {
            fprintf(stderr, "%s\n", e.msg[0] ? e.msg : terrain);
            ter_tiles_close(tiles);
            return CLI_BAD_INPUT;
        }
        g = reg.grid;
        row0 = reg.row0, col0 = reg.col0;
        bx = reg.x, by = reg.y, cx = reg.cam_x, cy = reg.cam_y;
        floor_depth = reg.depth;
    } else {
        if ((rc = load_world(terrain, &g, NULL)) != CLI_OK)
            return rc;
        whole = g;
    }
    ter_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.verts = malloc(nv * sizeof *mesh.verts);
    mesh.index = malloc(3 * nt * sizeof *mesh.index);
    mesh.blocks = malloc(nb * sizeof *mesh.blocks);
    uint32_t *vis = malloc(3 * nt * sizeof *vis);
    uint32_t *remap = malloc(nv * sizeof *remap);
    mesh.vert_cap = nv;
    mesh.tri_cap = nt;
    mesh.block_cap = nb;
    rc = CLI_OK;
    if (!mesh.verts || !mesh.index || !mesh.blocks || !vis || !remap) {
        fprintf(stderr, "auvsim terrain mesh: out of memory for %zu vertices\n", nv);
        rc = CLI_BAD_INPUT;
        goto out;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (ter_vtra_build(&g, &p, bx, by, &mesh) != TER_OK) {
        fprintf(stderr, "auvsim terrain mesh: build failed\n");
        rc = CLI_BAD_INPUT;
        goto out;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double us = (t1.tv_sec - t0.tv_sec) * 1e6 + (t1.tv_nsec - t0.tv_nsec) * 1e-3;
    long formula = ter_vtra_formula(p.horizon, p.levels, p.max_res);
    printf("terrain: %s (%d x %d posts, %.2f x %.2f m)\n", terrain, whole.cols, whole.rows,
           whole.dx, whole.dy);
    if (tiles)
        printf("region: %d x %d posts of the mosaic from post row %ld col %ld, made from its "
               "cells (the mosaic is not assembled)\n",
               g.cols, g.rows, row0, col0);
    printf("vtra: horizon %d, levels %d, max-res %d, r0 %d, morph %s\n", p.horizon, p.levels,
           p.max_res, mesh.r0, p.morph ? "on" : "off");
    printf("observer: %.3f, %.3f m (mesh centred at post row %.2f col %.2f)%s\n", x, y,
           mesh.pr + (double)row0, mesh.pc + (double)col0,
           mesh.clipped ? "; clipped: the grid is smaller than the horizon" : "");
    printf("vertices: %zu\n", mesh.vert_count);
    printf("triangles: %zu\n", mesh.tri_count);
    printf("formula: r0^2 (3L+1) = %ld (%s)\n", formula,
           (long)mesh.vert_count == formula ? "exact" : "differs: clipped at the grid edge");
    printf("build: %.1f us\n", us);
    size_t ntri = mesh.tri_count;
    const uint32_t *tris = mesh.index;
    if (cull) {
        double fz = (tiles ? floor_depth : ter_depth_normal(&g, x, y, NULL)) - 50.0;
        ter_frustum fr = {cx, cy, fz, hd * TER_DEG, 0.0, fv * TER_DEG, 60 * TER_DEG, 1e12};
        ter_cull_stats st;
        ntri = ter_cull(&mesh, true, hd * TER_DEG, fv * TER_DEG, &fr, vis, nt, &st);
        tris = vis;
        printf("cull: heading %.1f deg, fov %.1f deg, sector %c, camera 50 m above the floor, "
               "level\n", hd, fv, "NESW"[st.sector]);
        printf("culled vertices: %zu (sector clip removed %zu, block frustum removed %zu)\n",
               st.verts_out, st.verts_removed_sector, st.verts_removed_frustum);
        printf("culled triangles: %zu\n", st.tris_out);
    } else if (heading || fov) {
        fprintf(stderr, "note: --heading/--fov only matter with --cull\n");
    }
    if (obj) {
        fio_file of; /* a temporary file renamed into place when whole */
        if (fio_open(&of, obj) != 0) {
            fprintf(stderr, "%s: cannot write: %s\n", obj, strerror(errno));
            rc = CLI_BAD_INPUT;
            goto out;
        }
        FILE *f = of.f;
        fprintf(f, "# auvsim terrain mesh --terrain %s --horizon %d --levels %d --max-res %d "
                   "--at %.17g,%.17g%s%s\n# v: north east depth (world metres); %zu triangles\n",
                terrain, p.horizon, p.levels, p.max_res, x, y, cull ? " --cull" : "",
                p.morph ? " --morph" : "", ntri);
        for (size_t i = 0; i < mesh.vert_count; i++)
            remap[i] = UINT32_MAX;
        uint32_t nout = 0;
        for (size_t t = 0; t < 3 * ntri; t++)
            if (remap[tris[t]] == UINT32_MAX) {
                const ter_vertex *v = mesh.verts + tris[t];
                remap[tris[t]] = ++nout;
                fprintf(f, "v %.3f %.3f %.3f\n", whole.x0 + (v->row + row0) * whole.dy,
                        whole.y0 + (v->col + col0) * whole.dx, (double)v->z);
            }
        for (size_t t = 0; t < ntri; t++)
            fprintf(f, "f %u %u %u\n", remap[tris[3 * t]], remap[tris[3 * t + 1]],
                    remap[tris[3 * t + 2]]);
        if (fio_commit(&of) != 0) {
            fprintf(stderr, "%s: write failed: %s (nothing written there)\n", obj,
                    strerror(errno));
            rc = CLI_BAD_INPUT;
            goto out;
        }
        printf("obj: %s (%u vertices, %zu triangles)\n", obj, nout, ntri);
    }
out:
    free(mesh.verts);
    free(mesh.index);
    free(mesh.blocks);
    free(vis);
    free(remap);
    ter_grid_free(&g);
    ter_tiles_close(tiles); /* whole is its header: no posts */
    return rc;
}

int cmd_terrain(int argc, char **argv)
{
    static const char *usage = "usage: auvsim terrain info FILE | auvsim terrain mesh ... (--help)";
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        FILE *f = argc < 2 ? stderr : stdout;
        fprintf(f, "%s\n  info FILE   grid size, spacing, georeference, z range, voids and how "
                   "they were filled\n  mesh ...    build one VTRA mesh and print its counts; "
                   "--obj writes it\n", usage);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    if (!strcmp(argv[1], "info"))
        return cmd_info(argc - 1, argv + 1);
    if (!strcmp(argv[1], "mesh"))
        return cmd_mesh(argc - 1, argv + 1);
    fprintf(stderr, "auvsim terrain: unknown subcommand '%s'\n%s\n", argv[1], usage);
    return CLI_USAGE;
}
