/* SPDX-License-Identifier: MIT
 * ter.h: auvsim's terrain module, the contract. Real bathymetry grids, the
 * built-in `bay` world, and the Variable Terrain Resolution Algorithm (VTRA)
 * of Lewicz (NPS 1990, ch. III-IV), extended with outer-band morphing,
 * incremental update, per-block frustum culling and cell paging.
 *
 * Conventions, once for the whole header:
 *   - World frame: x north, y east, z depth (positive down), metres, from the
 *     grid's centre (ter_grid.x0/y0 say where post (0,0) sits). depth is
 *     -elevation. World positions are double; mesh vertices are float offsets
 *     from a double origin (camera-relative floats for the GPU).
 *   - Grid posts: `row` counts north (row 0 is the southernmost row), `col`
 *     counts east. Post (row, col) sits at x = x0 + row*dy, y = y0 + col*dx.
 *   - Angles: headings in degrees clockwise from north in the CLI, radians in
 *     this API unless a name ends in _deg.
 *   - Triangles wind counter-clockwise seen from above on a map (east right,
 *     north up), i.e. clockwise in (x north, y east) coordinates.
 *   - Threads: everything here is pure and re-entrant on the data passed in,
 *     except the pager (ter_pager_*), which owns ONE background loader thread;
 *     its functions must be called from one thread (the engine's terrain
 *     thread). A ter_grid is read-only after loading and may be shared by any
 *     number of readers.
 *   - Errors: functions that can fail on input return a ter_status and fill a
 *     ter_error with "file:line: message" or "file: message".
 */
#ifndef AUVSIM_TER_H
#define AUVSIM_TER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TER_PI 3.14159265358979323846
#define TER_DEG (TER_PI / 180.0) /* radians per degree */

/* ---------------------------------------------------------------- errors */

typedef enum ter_status {
    TER_OK = 0,
    TER_ERR_IO,       /* cannot open / read / write */
    TER_ERR_FORMAT,   /* malformed, corrupt or truncated file */
    TER_ERR_ARG,      /* bad parameter (horizon not a power of two, ...) */
    TER_ERR_NOMEM,    /* allocation failed */
    TER_ERR_CAPACITY, /* caller buffer too small */
    TER_ERR_UNSUPPORTED /* format needs GDAL, which is not built in */
} ter_status;

typedef struct ter_error {
    ter_status status;
    char msg[512]; /* "file:line: message" or "file: message" */
} ter_error;

/* ------------------------------------------------------------------ grids */

typedef enum ter_crs {
    TER_CRS_NONE = 0,   /* local metres only */
    TER_CRS_GEOGRAPHIC, /* lon/lat degrees */
    TER_CRS_PROJECTED   /* easting/northing in CRS units (usually metres) */
} ter_crs;

/* Georeference of the posts, after any flip: post (row, col) is at CRS
 * coordinate (east0 + col*step_e, north0 + row*step_n); step_e, step_n > 0. */
typedef struct ter_georef {
    ter_crs crs;
    double east0, north0;   /* CRS coordinate of post (0,0), the SW post */
    double step_e, step_n;  /* CRS units per column / per row */
    char name[96];          /* e.g. "EPSG:4326" or "WGS 84 / Pseudo-Mercator" */
} ter_georef;

/* What loading found and did ("data hygiene"). */
typedef struct ter_report {
    char format[32];       /* "text", "raw-f32", "esri-ascii", "GTiff", "DTED", ... */
    long voids_filled;     /* NoData/void posts filled by neighbour diffusion */
    int void_passes;       /* diffusion passes the fill needed */
    long spikes_fixed;     /* posts replaced by their 7x7 median (see docs/terrain.md) */
    long land_posts;       /* posts with elevation > 0 (flagged TER_POST_LAND) */
    bool flipped;          /* the file stored rows north first (or south-up flag) and was flipped */
    bool has_nodata;
    double nodata;
} ter_report;

/* Per-post flags. */
enum {
    TER_POST_LAND = 1,   /* elevation > 0 */
    TER_POST_FILLED = 2, /* was a void / NoData, filled */
    TER_POST_SPIKE = 4   /* was an outlier, replaced */
};

/* Limits of a grid, checked by every loader before anything is allocated:
 * at most TER_MAX_SIDE posts a side and TER_MAX_POSTS posts in all (the
 * largest built-in bay, 20001^2; 3.6 GB at 9 bytes a post: elevation, normal
 * and flags), spacing from TER_MIN_SPACING to TER_MAX_SPACING metres, and at
 * least 1/TER_MIN_VALID_DIVISOR of the posts valid (the void fill must not
 * invent the terrain). A file is also checked to be big enough to hold the
 * posts it declares (text: 2 bytes a value; raw: 4; compressed rasters:
 * TER_MAX_RATIO grid bytes a file byte, above 64 MiB), so that a few bytes
 * cannot ask for gigabytes. Every finite post is within TER_MAX_ELEVATION
 * metres of sea level (the Earth's relief spans -11 km to +9 km; a value
 * beyond 100 km is not an elevation, and its slopes would overflow the
 * normals' float arithmetic). */
#define TER_MAX_SIDE 200000
#define TER_MAX_POSTS 400040001L
#define TER_MIN_SPACING 1e-3
#define TER_MAX_SPACING 1e6
#define TER_MIN_VALID_DIVISOR 100
#define TER_MAX_RATIO 4096
#define TER_MAX_ELEVATION 1e5

typedef struct ter_grid {
    int cols, rows;      /* posts east, posts north (each >= 2) */
    double dx, dy;       /* metres between columns (east) and rows (north) */
    double x0, y0;       /* world x (north) of row 0, world y (east) of col 0 */
    float *elev;         /* rows*cols elevations, metres, positive up, row-major */
    int16_t *nrm;        /* 2 per post: unit normal's north, east parts * 32767 */
    uint8_t *flags;      /* TER_POST_* per post */
    float emin, emax;    /* elevation range after hygiene */
    ter_georef geo;
    ter_report report;
} ter_grid;

/* Allocate a grid of rows x cols posts at spacing dx (east) x dy (north),
 * elevations 0, centred on the world origin. ter_grid_free releases it. */
ter_status ter_grid_create(ter_grid *g, int cols, int rows, double dx, double dy);
void ter_grid_free(ter_grid *g);
/* A flat floor at `depth` metres (a pool or test tank floor). */
ter_status ter_grid_flat(ter_grid *g, int cols, int rows, double dx, double dy, double depth);
/* After writing elev[] (NAN marks a void): fill voids, fix spikes (when
 * fix_spikes), flag land, compute normals (four adjacent facets, once) and
 * the range. Loaders call it; call it yourself after filling a grid. */
void ter_grid_finish(ter_grid *g, bool fix_spikes);

static inline long ter_post_index(const ter_grid *g, int row, int col)
{
    return (long)row * g->cols + col;
}
/* Depth (positive down) and unit normal (world frame, pointing up: nz < 0) of
 * one post. */
double ter_post_depth(const ter_grid *g, int row, int col);
void ter_post_normal(const ter_grid *g, int row, int col, float n[3]);

/* ---------------------------------------------------------------- loaders */

/* Load any supported file: the auvsim text grid (first line "auvsim-grid 1"),
 * ESRI ASCII (.asc, built in), raw float32 (.f32/.raw with a "FILE.hdr"
 * sidecar in text-grid header syntax), and with GDAL everything GDAL reads
 * (GeoTIFF, DTED .dt0/.dt1/.dt2, NetCDF, GMT ...). The result is north-aligned
 * (row 0 south), hygienic, with normals, centred on the world origin. */
ter_status ter_load(ter_grid *g, const char *path, ter_error *err);
ter_status ter_load_text(ter_grid *g, const char *path, ter_error *err);
ter_status ter_load_esri_ascii(ter_grid *g, const char *path, ter_error *err);

typedef struct ter_raw_desc {
    int cols, rows;
    double dx, dy;       /* metres */
    bool north_first;    /* first row in the file is the northernmost */
    bool depth_positive; /* values are depths (positive down) rather than elevations */
    bool has_nodata;
    double nodata;
} ter_raw_desc;
/* Raw little-endian float32, rows*cols values, dims given explicitly. */
ter_status ter_load_raw(ter_grid *g, const char *path, const ter_raw_desc *d, ter_error *err);
/* GDAL path (TER_ERR_UNSUPPORTED when built without GDAL). */
ter_status ter_load_gdal(ter_grid *g, const char *path, ter_error *err);
bool ter_have_gdal(void);
/* Write the auvsim text grid (for tools and tests); `%.9g` per value. */
ter_status ter_save_text(const ter_grid *g, const char *path, ter_error *err);

/* A mosaic of georeferenced cells (world "tiles:DIR", docs/terrain.md):
 * every raster GDAL reads in DIR (GeoTIFF tiles, DTED cells, ESRI ASCII with
 * a .prj ...), placed by its own georeference into the CRS and lattice of
 * the first cell by name. Cells in that CRS on that lattice are copied post
 * for post (seams match exactly); others are reprojected with GDAL's warper
 * (bilinear). Where cells overlap the first by name is kept and the largest
 * difference is reported; posts no cell covers are voids, filled as for
 * single grids. A file that cannot be read is reported and left out (its
 * area is a gap). Needs GDAL (TER_ERR_UNSUPPORTED otherwise). */
#define TER_MOSAIC_MAX_CELLS 4096
#define TER_MOSAIC_MAX_POSTS (64L * 1024 * 1024) /* 576 MB of grid at 9 bytes a post */
typedef struct ter_mosaic_cell {
    char file[256];         /* name within DIR */
    char format[32];        /* GDAL driver, "" when it failed */
    char crs[96];
    int cols, rows;
    int col0, row0;         /* its first post in the mosaic (row 0 south) */
    bool reprojected;
    bool failed;
    char error[256];        /* why it failed */
} ter_mosaic_cell;
typedef struct ter_mosaic_report {
    int cell_count, failed_count, reprojected_count, skipped_files;
    ter_mosaic_cell *cells; /* cell_count, by file name */
    char crs[96];           /* the mosaic's (the first cell's) */
    long overlap_posts;     /* posts covered by more than one cell */
    int overlap_pairs;      /* cell pairs that overlap */
    double overlap_max_diff; /* m, largest |difference| where they overlap */
    long gap_posts;         /* posts no cell covers (filled) */
} ter_mosaic_report;
ter_status ter_mosaic_load(ter_grid *g, const char *dir, ter_mosaic_report *rep, ter_error *err);
void ter_mosaic_report_free(ter_mosaic_report *rep);

/* The paged mosaic (world "tiles:DIR" as the program flies it,
 * docs/terrain.md "Paging"): the same placement as ter_mosaic_load, but
 * only an index is kept (each file's size, georeference, CRS and footprint,
 * a coarse summary and the broad phase's pyramid), and the pager's loader
 * makes each cell of cell_posts posts from the files that cover it
 * (ter_tiles_load_cell is its ter_cell_load_fn, user = the ter_tiles).
 * Memory does not grow with the mosaic but for the index (about 0.04 bytes
 * a post: 666 KB for 8 x 8 files of 512^2 posts). The open reads every file once, a cell's window at a
 * time (the report's figures, the pyramid, the coarse summary).
 *
 * A cell's posts are a function of the files alone. Hygiene reaches a
 * bounded neighbourhood: the cell is made from its posts and
 * TER_TILES_MARGIN posts around them; the void fill runs
 * TER_TILES_FILL_REACH passes of the single grid's diffusion (so a void
 * within that many posts of data gets the single grid's value exactly) and
 * voids farther from data take the coarse summary (every TER_TILES_COARSE-th
 * post of the raw mosaic, its voids diffused), bilinear; spikes and normals
 * as for one grid (their reach, 12 and 1 posts, is within the margin). */
#define TER_TILES_MARGIN 32
#define TER_TILES_FILL_REACH 16
#define TER_TILES_COARSE 16
#define TER_TILES_BLOCK 16 /* the pyramid's finest blocks, in post steps */
typedef struct ter_tiles ter_tiles;
/* header gets the mosaic's size, spacing, placement, georeference, range
 * and hygiene counts, with no posts (elev, nrm, flags NULL; do not query
 * it, do not free it); its report.void_passes is 0, or
 * TER_TILES_FILL_REACH + 1 when some voids lay farther from data (filled
 * from the coarse summary). rep (optional) gets ter_mosaic_load's report;
 * a file that opens but cannot be read in the streaming pass is left out
 * and reported as failed, as at the index. */
ter_status ter_tiles_open(ter_tiles **t, const char *dir, int cell_posts, ter_grid *header,
                          ter_mosaic_report *rep, ter_error *err);
void ter_tiles_close(ter_tiles *t);
int ter_tiles_load_cell(void *tiles, int ci, int cj, ter_grid *out, ter_error *err);
/* The mosaic in cells: returns cell_posts, the counts in *north, *east. */
int ter_tiles_cells(const ter_tiles *t, int *north, int *east);
/* ter_shallow_box for the mosaic: no deeper than the least post depth of
 * the blocks of TER_TILES_BLOCK cells the box touches (so conservative). */
double ter_tiles_shallow_box(const ter_tiles *t, double xmin, double ymin, double xmax,
                             double ymax);
/* The index's bytes (the files' entries, the coarse summary, the pyramid). */
size_t ter_tiles_index_bytes(const ter_tiles *t);
/* The part of the paged mosaic that one VTRA mesh reads (`auvsim terrain
 * mesh --terrain tiles:DIR`, docs/terrain.md "One mesh of a paged
 * mosaic"): the posts within a few outer steps of the mesh's outer block,
 * made from the cells by the pager's cell loader, so memory grows with the
 * horizon, not the mosaic. ter_vtra_build(&grid, p, x, y) equals the
 * assembled mosaic's ter_vtra_build(p, at the caller's x, y) with every
 * vertex's row and column less row0 and col0: posts, depths, gradients,
 * normals, morph and triangles bit for bit (x, y are placed so that the
 * builder's post coordinate of the observer is exact); the vertices' x, y
 * (floats from the mesh's origin) to within their rounding. */
typedef struct ter_tiles_region {
    ter_grid grid;      /* the posts; free with ter_grid_free */
    int row0, col0;     /* grid's post (0, 0) in the mosaic (row 0 south) */
    double x, y;        /* the observer for ter_vtra_build, in grid's frame */
    double cam_x, cam_y; /* the caller's (x, y) in grid's frame (the culling camera) */
    double depth;       /* the floor at the caller's (x, y), as ter_depth_normal of the
                           assembled mosaic gives it (n NULL), bit for bit */
} ter_tiles_region;
/* TER_ERR_ARG for bad params, TER_ERR_CAPACITY when the region is over
 * max_posts, a loader error (a file gone since the open) otherwise. */
struct ter_vtra_params; /* below, "VTRA" */
ter_status ter_tiles_mesh_region(const ter_tiles *t, const struct ter_vtra_params *p, double x,
                                 double y, long max_posts, ter_tiles_region *out,
                                 ter_error *err);

/* Worlds by name: "bay" (built in), "flat" (a 1025x1025 flat floor at 100 m),
 * "tiles:DIR" (ter_mosaic_load), "terrain:FILE" or a bare file path. */
ter_status ter_world(ter_grid *g, const char *name, ter_error *err);

/* The built-in Monterey-Bay-like bathymetry. The world origin (the grid's
 * centre, where the pilot and the demo start) is on the inner shelf, about
 * 80 m deep, ~2.5 km south and 3 km west of the canyon head; the coast (a
 * bay between two headlands) is ~10 km east. The canyon runs west-south-west
 * across the shelf and the slope to a raised fan on the abyssal plain ~90 km
 * west; about two thirds of the grid is sea. Deterministic (integer hash
 * noise); features scale with the extent, (posts - 1) * spacing. */
typedef struct ter_bay_desc {
    int posts;        /* posts per side (default 4097, at most 20001) */
    double spacing;   /* metres (default 75) */
    uint32_t seed;    /* default 1990 */
} ter_bay_desc;
ter_bay_desc ter_bay_default(void);
ter_status ter_bay_generate(ter_grid *g, const ter_bay_desc *d);

/* Named points of a bay (world metres), in this order: "origin" (the start),
 * "canyon_head", then down the canyon axis "canyon_shelf" (8 km from the
 * head), "canyon_shelf_break" (16 km), "canyon_slope" (35 km),
 * "canyon_mouth" (72 km), then "fan" (the fan's centre) and "coast_east"
 * (the beach due east of the origin). Flying them in order follows the
 * canyon seaward. The along-axis distances scale with the extent like the
 * bay. Writes at most cap points; returns TER_BAY_LANDMARKS. */
#define TER_BAY_LANDMARKS 8
typedef struct ter_bay_landmark {
    const char *name; /* static string */
    double x, y;      /* world metres, x north, y east */
} ter_bay_landmark;
int ter_bay_landmarks(const ter_bay_desc *d, ter_bay_landmark *out, int cap);
/* The canyon head of the default bay (ter_bay_default()), world metres;
 * about 200 m deep there, the origin about 86 m (docs/terrain.md lists all
 * the points with their depths). */
#define TER_BAY_CANYON_HEAD_X 2500.0
#define TER_BAY_CANYON_HEAD_Y 3000.0

/* ---------------------------------------------------------------- queries */

/* Sea-floor depth at world (x north, y east), bilinear between posts; NAN
 * outside the grid. */
double ter_depth(const ter_grid *g, double x, double y);
/* Same, clamped to the grid's edge instead of NAN, plus the bilinear normal. */
double ter_depth_normal(const ter_grid *g, double x, double y, float n[3]);
/* ter_depth_normal() in two steps, for callers that query many points close
 * together (a hull's contact points, ~0.5 m apart on a grid of ~75 m cells):
 * ter_cell_coords gives the clamped fractional post coordinates of (x, y)
 * and the cell they fall in, ter_cell_read reads that cell's four posts and
 * decodes their normals once, and ter_cell_depth_normal evaluates the
 * bilinear depth and normal at any (fr, fc) of that cell. The three give
 * ter_depth_normal()'s bits exactly (it is made of them). */
typedef struct ter_cell {
    int row, col;   /* the south-west post */
    double z[4];    /* elevations of posts (row, col), (row, col+1), (row+1, col), (row+1, col+1) */
    float n[4][3];  /* their normals, in the same order */
} ter_cell;
void ter_cell_coords(const ter_grid *g, double x, double y, double *fr, double *fc, int *row,
                     int *col);
void ter_cell_read(const ter_grid *g, int row, int col, ter_cell *cell);
double ter_cell_depth_normal(const ter_cell *cell, double fr, double fc, float n[3]);
/* Distance along a ray from world point o (x, y, z=depth) in unit direction d
 * to the first crossing of the floor (the bilinear surface), within max_dist.
 * Returns true and *dist on a hit; false when none (or o is outside). Marches
 * at a quarter post spacing then bisects to 1 mm. */
bool ter_ray(const ter_grid *g, const double o[3], const double d[3], double max_dist,
             double *dist);

/* The shallowest floor within a box, for broad phases (the contacts test it
 * before they query the floor point by point): a pyramid of per-block
 * shallowest post depths, built once per grid. Level k holds, for each block
 * of 2^k x 2^k cells, the least depth of its (2^k + 1)^2 posts; small boxes
 * read the posts themselves, so the finest stored level is 4 x 4 cells
 * (1/16 of the grid's posts, as floats). Read-only after building: any
 * number of threads may query it at once. */
#define TER_SHALLOW_LEVELS 24
typedef struct ter_shallow {
    const ter_grid *g;                  /* the grid it summarises (not owned) */
    int levels;                         /* stored levels, 2 .. levels + 1 */
    int rows[TER_SHALLOW_LEVELS];       /* blocks north at level k + 2 */
    int cols[TER_SHALLOW_LEVELS];       /* blocks east */
    float *min_depth[TER_SHALLOW_LEVELS]; /* rows x cols, least post depth, m */
} ter_shallow;
/* Build the pyramid of g (which must outlive it). TER_ERR_NOMEM on failure
 * (nothing left allocated). */
ter_status ter_shallow_build(ter_shallow *p, const ter_grid *g);
void ter_shallow_free(ter_shallow *p);
/* A depth no shallower than the floor ter_depth_normal() gives anywhere in
 * the box [xmin, xmax] x [ymin, ymax] (world metres; clamped to the grid's
 * edge as ter_depth_normal clamps): the least post depth of the cells the
 * box touches. Conservative: every such query returns >= this (the bilinear
 * surface lies between its posts). -INFINITY for a box that is not finite. */
double ter_shallow_box(const ter_shallow *p, double xmin, double ymin, double xmax,
                       double ymax);

/* ------------------------------------------------------------------- VTRA */

#define TER_MAX_LEVELS 12

/* VTRA parameters: horizon in posts (power of two), levels L >= 1, finest
 * step max_res M (1, 2, 4 ...). r0 = horizon / (M * 2^(L-1)) must be >= 2.
 * Level 0 (the core) is a 2r0 x 2r0 block at step M; level k is a 2r0 x 2r0
 * block at step M*2^k minus the r0 x r0 posts the finer level covers. */
typedef struct ter_vtra_params {
    int horizon;
    int levels;
    int max_res;
    bool morph;        /* blend each level's outer band toward the coarser level */
    float morph_band;  /* band width as a fraction of r0 (default 0.3) */
} ter_vtra_params;
ter_vtra_params ter_vtra_default(void); /* 256, 4, 1 (the thesis defaults), morph on */

/* Exact count of the formula: r0^2 (3L + 1). */
long ter_vtra_formula(int horizon, int levels, int max_res);
/* Validates params; fills the capacities a build needs. */
ter_status ter_vtra_capacity(const ter_vtra_params *p, size_t *verts, size_t *tris,
                             size_t *blocks);

typedef struct ter_vertex {
    float x, y, z;     /* offset from mesh origin (x north, y east), z = drawn depth */
    float nx, ny, nz;  /* unit normal, world frame, pointing up */
    float z0, z1;      /* the post's own depth and its coarse-level morph target */
    float morph;       /* 0..1: z = z0 + morph*(z1 - z0), and the normal likewise */
    float g0[2], g1[2]; /* depth gradient (d depth / d north, / d east) at the post's own
                           level step, and at its coarse-level morph target (made like z1);
                           the normal is that of g0 + morph*(g1 - g0), so it morphs as the
                           height does and a coarse level is lit by its own relief */
    int32_t row, col;  /* the grid post */
    uint16_t level;    /* 0 = core */
    uint16_t flags;    /* TER_VERT_* */
} ter_vertex;
enum { TER_VERT_VISIBLE = 1 };

/* A block: a contiguous run of triangles with its bounds, for culling. */
typedef struct ter_block {
    uint32_t first_tri, tri_count;
    int32_t rmin, rmax, cmin, cmax; /* post bounds */
    float zmin, zmax;               /* depth bounds over z0 and z1 */
} ter_block;

/* A mesh in caller-owned buffers (sizes from ter_vtra_capacity). Indexed
 * triangles, 3 uint32 per triangle into verts. The rest is the builder's
 * state for ter_vtra_update; treat it as read-only. */
typedef struct ter_mesh {
    ter_vertex *verts;
    size_t vert_cap;
    uint32_t *index;
    size_t tri_cap;
    ter_block *blocks;
    size_t block_cap;
    /* outputs */
    size_t vert_count, tri_count, block_count;
    double origin_x, origin_y; /* world position the vertex x, y are relative to */
    bool clipped;              /* the grid was smaller than the horizon: mesh clipped */
    /* builder state */
    ter_vtra_params p;
    int r0;
    double pr, pc;                   /* placement point, post units (clamped observer) */
    int br[TER_MAX_LEVELS], bc[TER_MAX_LEVELS]; /* block origins, level-step units */
    uint32_t vbase[TER_MAX_LEVELS + 1];
    uint32_t tbase[TER_MAX_LEVELS + 1]; /* cells of level k, then zipper k-1|k */
    uint32_t bbase[TER_MAX_LEVELS + 1];
    const ter_grid *grid;
} ter_mesh;

/* Build the whole mesh around world (x, y). */
ter_status ter_vtra_build(const ter_grid *g, const ter_vtra_params *p, double x, double y,
                          ter_mesh *m);
/* Move the observer: in each level whose block or hole moved, vertices that
 * stay are moved to their new slots and only the posts the move exposed are
 * made; triangles are re-emitted only where a hole moved, block bounds only
 * where vertices changed; then the morph bands are re-blended. The same
 * result as ter_vtra_build at (x, y), bit for bit except the vertex x, y,
 * which stay relative to the mesh's origin (a full rebuild happens when the
 * outer level moves far or the mesh is clipped). *levels_rebuilt (optional)
 * counts the levels whose vertices changed. */
ter_status ter_vtra_update(ter_mesh *m, double x, double y, int *levels_rebuilt);

/* Move the mesh onto grid g2 whose post (r, c) holds the data of post
 * (r + dr, c + dc) of the mesh's grid (the pager's next window, which
 * overlaps the last one), then update to (x, y) as ter_vtra_update does.
 * With dr, dc multiples of the coarsest step (max_res 2^(levels-1)) the
 * vertices and triangles are kept, their post indices shifted, and only
 * the vertices near either grid's edge are made again; otherwise, or for a
 * clipped mesh, it is a full build on g2. Either way the result equals
 * ter_vtra_build(g2, ..., x, y) as ter_vtra_update's does. */
ter_status ter_vtra_rebase(ter_mesh *m, const ter_grid *g2, long dr, long dc, double x,
                           double y, int *levels_rebuilt);

/* ---------------------------------------------------------------- culling */

typedef struct ter_frustum {
    double x, y, z;              /* camera, world */
    double heading, pitch;       /* radians; pitch up positive */
    double hfov, vfov;           /* full angles, radians */
    double far_dist;             /* metres */
} ter_frustum;

typedef struct ter_cull_stats {
    size_t tris_in, tris_out;
    size_t verts_in, verts_out;         /* referenced vertices */
    size_t verts_removed_sector;        /* by the heading-sector clip */
    size_t verts_removed_frustum;       /* further removed by the block frustum test */
    int sector;                         /* 0 N, 1 E, 2 S, 3 W */
    double rmin, rmax, cmin, cmax;      /* sector clip box, post units */
} ter_cull_stats;

/* Cull into out_index (capacity out_cap triangles): the thesis's heading-
 * sector row/column clip (Fig 3.4, generalised to any FOV: the box bounding
 * the view wedge within the horizon square) when sector is true, then a
 * frustum test per block with its depth range when fr is non-NULL. Sets
 * TER_VERT_VISIBLE on kept vertices. Returns the kept triangle count. */
size_t ter_cull(ter_mesh *m, bool sector, double heading, double fov, const ter_frustum *fr,
                uint32_t *out_index, size_t out_cap, ter_cull_stats *st);

/* -------------------------------------------------------- auto-resolution */

typedef struct ter_auto_params {
    int h_min, h_max;          /* horizon bounds, posts, powers of two */
    double alt0;               /* altitude (m above floor) where horizon doubles from h_min */
    double hysteresis;         /* fraction, e.g. 0.15 */
    double steep_slope;        /* |grad| above which the horizon halves (e.g. 0.3) */
    int l_min, l_max;          /* level bounds */
    double target_ms;          /* frame time target */
    double band;               /* dead band fraction around target (e.g. 0.2) */
    double ema_alpha;          /* smoothing of the frame time (e.g. 0.2) */
    double min_dwell_s;        /* at least this long between level changes (1 s) */
} ter_auto_params;
ter_auto_params ter_auto_default(void);

typedef struct ter_auto_state {
    int horizon, levels;
    double ema_ms;
    double since_change_s;
} ter_auto_state;

/* Horizon for an altitude above the floor and the local slope, with
 * hysteresis around each doubling altitude. Pure. */
int ter_auto_horizon(const ter_auto_params *p, int current, double altitude, double slope);
/* One frame: new state from the old, the measured frame time and dt. Pure. */
ter_auto_state ter_auto_step(const ter_auto_params *p, ter_auto_state s, double altitude,
                             double slope, double frame_ms, double dt_s);

/* ---------------------------------------------------------------- paging */

/* A mosaic of square cells of `cell_posts` posts per side; neighbours share
 * their edge row/column (DTED style), so cell (ci, cj) starts at post
 * (ci*(cell_posts-1), cj*(cell_posts-1)) of the mosaic. The loader callback
 * runs on the pager's thread and fills `out` (any ter_load*), or returns
 * non-zero when the cell is absent (filled with `absent_depth`). */
typedef int ter_cell_load_fn(void *user, int ci, int cj, ter_grid *out, ter_error *err);
/* The memory a pager holds is bounded (ter_pager_stats.budget_bytes):
 * max_cells resident cells, at most TER_PAGER_RETIRED dropped cells that a
 * floor read may still be reading (freed as soon as none is inside; the
 * loader waits for that before it drops another), the flat cell of failed
 * loads and two windows, at 9 bytes a post. */
#define TER_PAGER_RETIRED 4

typedef struct ter_pager_desc {
    int cell_posts;          /* e.g. 1201 */
    int cells_north, cells_east; /* mosaic size in cells */
    double dx, dy;           /* metres */
    double x0, y0;           /* world position of mosaic post (0,0) */
    ter_cell_load_fn *load;
    void *user;
    int max_cells;           /* resident cell cache bound (>= 18: two 3x3 windows) */
    double absent_depth;
    double horizon_m;        /* the VTRA horizon in metres (for the trigger) */
    int posts_north, posts_east; /* the source's extent in posts, where its last cells are
                                    partial (0: whole cells); floor reads clamp to it */
} ter_pager_desc;

typedef struct ter_pager ter_pager;
typedef struct ter_pager_stats {
    int resident, loading, loads_done, loads_failed, evictions, windows_built;
    long reader_waits;       /* floor reads that found their cell absent and waited for it */
    long prefetched;         /* cells queued by ter_pager_prefetch (the batch look-ahead) */
    double load_ms_ema;      /* measured per-cell load time */
    size_t resident_bytes;   /* the cells held (loaded, or dropped and not yet freed), the flat
                                cell and the two windows once made, in bytes */
    size_t budget_bytes;     /* the most that can be: max_cells (plus the retired ones
                                readers may still hold), the flat cell and the two windows */
    bool windows_allocated;  /* the two windows are made at the first ter_pager_update; a
                                batch run (floor reads and prefetches only) never has them */
    double trigger_m;        /* horizon + speed * load time * 2 */
} ter_pager_stats;

ter_pager *ter_pager_create(const ter_pager_desc *d, ter_error *err);
void ter_pager_destroy(ter_pager *p);
/* Tell the pager where the observer is and how fast it moves (m/s). Queues
 * loads of cells within the trigger distance and, when the observer has
 * left the centre cell, a new 3x3 window; never blocks. */
void ter_pager_update(ter_pager *p, double x, double y, double speed);
/* The look-ahead without a window (batch runs: `run`, `mission run`,
 * `stress`): queue the loads of the cells within the horizon (horizon_m) of
 * the observer's track from (x, y) over the next lead_s seconds at (vn, ve)
 * m/s (north, east), nearest first, and mark those resident as wished (the
 * last to be dropped): at most max_wish distinct cells and at most
 * max_cells / 2. Returns how many it wished. Never blocks on a load; any
 * thread. The floor reads' answers do not depend on it: a read that finds
 * its cell absent still waits for it (reader_waits counts those), so a
 * late look-ahead costs time, never a different result. */
int ter_pager_prefetch(ter_pager *p, double x, double y, double vn, double ve, double lead_s,
                       int max_wish);
/* The current window (3x3 cells, shared edges de-duplicated) as a grid in
 * world coordinates, or NULL before the first one is ready. Valid until the
 * next ter_pager_update or ter_pager_wait that returns a new one. Returns the
 * window's generation in *gen when gen is non-NULL. */
const ter_grid *ter_pager_window(ter_pager *p, unsigned *gen);
/* Block until the queue is empty (tests, start-up). */
void ter_pager_wait(ter_pager *p);
ter_pager_stats ter_pager_get_stats(ter_pager *p);
/* The floor from the cells themselves, from any thread (the dynamics' floor
 * contact and altitude), clamped at the mosaic's edge like
 * ter_depth_normal: the same bilinear formula on the same posts, so a
 * mosaic cut from a grid answers exactly as the grid does. Lock-free while
 * the cell is resident (RCU-style: the loader frees a dropped cell only
 * once no reader is inside); otherwise the caller waits while the loader
 * thread loads it first, so the answer never depends on timing. A cell
 * that failed to load reads as a flat floor at absent_depth. */
double ter_pager_depth_normal(ter_pager *p, double x, double y, float n[3]);
/* The same read where the cell is resident (or failed, a flat floor), and
 * NAN where it is not: never waits, never asks the loader. For the render
 * thread, which must not stall on a load (the terrain thread keeps the
 * observer's window resident; a far point, a DIS entity's, reads NAN until
 * its cell is loaded for another reason). */
double ter_pager_depth_peek(ter_pager *p, double x, double y, float n[3]);
/* "" or the last cell that failed to load and why ("cell 2,3: file: ..."). */
void ter_pager_error(ter_pager *p, char *buf, size_t size);

#ifdef __cplusplus
}
#endif

#endif
