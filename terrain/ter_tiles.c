/* SPDX-License-Identifier: MIT
 * ter_tiles.c: the paged mosaic (world "tiles:DIR", ter.h ter_tiles_*,
 * docs/terrain.md "Mosaics" and "Paging"). At open only an index is kept:
 * each file's size, georeference, CRS and footprint on the mosaic's lattice
 * (ter_mosaic.c places them, post for post or through GDAL's warper, as the
 * assembled mosaic does), a coarse summary for the void fill beyond its
 * reach, and the broad phase's pyramid of shallowest depths. The pager's
 * loader thread then makes each cell from the files that cover it: the
 * cell's posts plus TER_TILES_MARGIN around them, read with RasterIO (a
 * reprojected file through a warped VRT on its footprint), first file by
 * name kept, hygiene and normals, then cropped. A cell's posts are a
 * function of the files alone: every step reads a bounded neighbourhood
 * whose reach the margin covers (see ter_tiles_load_cell).
 *
 * The index is built in one streaming pass over the cells at open (one
 * cell's window in memory at a time): the report's figures (overlaps, gaps,
 * voids, spikes, land, range) come from it, exactly those of the assembled
 * mosaic except the voids beyond the fill's reach (see ter.h). */
#include "ter.h"
#include "ter_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef AUVSIM_HAVE_GDAL

ter_status ter_tiles_open(ter_tiles **out, const char *dir, int cell_posts, ter_grid *header,
                          ter_mosaic_report *rep, ter_error *err)
{
    (void)cell_posts;
    *out = NULL;
    memset(header, 0, sizeof *header);
    if (rep)
        memset(rep, 0, sizeof *rep);
    return ter__err(err, TER_ERR_UNSUPPORTED,
                    "tiles:%s: a mosaic of cells needs GDAL, and auvsim was built without it",
                    dir);
}
void ter_tiles_close(ter_tiles *t) { (void)t; }
int ter_tiles_load_cell(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    (void)user, (void)ci, (void)cj, (void)out;
    snprintf(err->msg, sizeof err->msg, "built without GDAL");
    return 1;
}
double ter_tiles_shallow_box(const ter_tiles *t, double xmin, double ymin, double xmax,
                             double ymax)
{
    (void)t, (void)xmin, (void)ymin, (void)xmax, (void)ymax;
    return -INFINITY;
}
size_t ter_tiles_index_bytes(const ter_tiles *t)
{
    (void)t;
    return 0;
}
int ter_tiles_cells(const ter_tiles *t, int *north, int *east)
{
    (void)t;
    *north = *east = 0;
    return 0;
}
ter_status ter_tiles_mesh_region(const ter_tiles *t, const ter_vtra_params *p, double x,
                                 double y, long max_posts, ter_tiles_region *out,
                                 ter_error *err)
{
    (void)t, (void)p, (void)x, (void)y, (void)max_posts;
    memset(out, 0, sizeof *out);
    return ter__err(err, TER_ERR_UNSUPPORTED, "a mosaic of cells needs GDAL");
}

#else

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#pragma GCC diagnostic pop
#include "ter_mosaic_internal.h"

/* One file of the index: where it lies, how it is read. */
typedef struct tile {
    ter_mosaic_cell *c; /* in the report: file, format, size, failed */
    double gt[6];
    int direct;
    int fc0, fr0, fw, fh; /* footprint on the lattice, north row first */
} tile;

struct ter_tiles {
    char dir[4096];
    int n;                 /* files by name */
    tile *t;
    ter_mosaic_report rep; /* its cells: the files */
    double mgt[6];         /* the lattice, north row first */
    OGRSpatialReferenceH msrs;
    int C, R;              /* posts east, north */
    int cell_posts, cells_north, cells_east;
    ter_grid hdr;          /* georeference, spacing, placement; no posts */
    /* the coarse summary: post (a, b) at mosaic post (min(a S, R-1), min(b S, C-1)) */
    int cr, cc;
    float *coarse;
    /* the broad phase: least depth of the posts of blocks of 2^k B cells */
    int levels;
    int brows[TER_SHALLOW_LEVELS], bcols[TER_SHALLOW_LEVELS];
    float *bmin[TER_SHALLOW_LEVELS];
};

/* The streaming pass's counts, over the posts each cell owns (its own
 * rows and columns, not the next cell's first; the last cells own the
 * mosaic's last row and column), so that every post is counted once. */
typedef struct tally {
    ter_mosaic_report *rep;
    unsigned char *pair; /* n x n */
    long valid;
    int bad; /* the file whose read failed, or -1 */
} tally;

static int imin(int a, int b) { return a < b ? a : b; }
static int imax(int a, int b) { return a > b ? a : b; }

/* Cell (ci, cj)'s posts in the mosaic (row 0 south): rows r0 .. r0 + n - 1,
 * of which it owns r0 .. own_r1 (clipped to the mosaic). */
static void cell_rows(const ter_tiles *t, int ci, int *r0, int *own_r1)
{
    const int n = t->cell_posts;
    *r0 = ci * (n - 1);
    *own_r1 = ci == t->cells_north - 1 ? t->R - 1 : imin(*r0 + n - 2, t->R - 1);
}
static void cell_cols(const ter_tiles *t, int cj, int *c0, int *own_c1)
{
    const int n = t->cell_posts;
    *c0 = cj * (n - 1);
    *own_c1 = cj == t->cells_east - 1 ? t->C - 1 : imin(*c0 + n - 2, t->C - 1);
}

/* Reopen a file of the index for a read (the loader keeps nothing open, so
 * GDAL's block cache holds no file between cells). */
static int reopen(const ter_tiles *t, const tile *f, ter__mosaic_src *sc, ter_error *err)
{
    char path[4352];
    snprintf(path, sizeof path, "%s/%s", t->dir, f->c->file);
    memset(sc, 0, sizeof *sc);
    CPLErrorReset();
    /* the driver the index found, and no directory listing: a reopen costs
     * no probing of every driver and sidecar */
    const char *const drivers[] = {f->c->format, NULL};
    /* an ESRI ASCII cell as Float64, as ter__gdal_open opens it at the index */
    const char *const float64[] = {"DATATYPE=Float64", NULL};
    const int aaigrid = strcmp(f->c->format, "AAIGrid") == 0;
    CPLSetThreadLocalConfigOption("GDAL_DISABLE_READDIR_ON_OPEN", "TRUE");
    sc->ds = GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, drivers,
                        aaigrid ? float64 : NULL, NULL);
    CPLSetThreadLocalConfigOption("GDAL_DISABLE_READDIR_ON_OPEN", NULL);
    if (!sc->ds) {
        const char *m = CPLGetLastErrorMsg();
        snprintf(err->msg, sizeof err->msg, "%s: %s", f->c->file,
                 m && *m ? m : "cannot be opened");
        return -1;
    }
    if (GDALGetRasterXSize(sc->ds) != f->c->cols || GDALGetRasterYSize(sc->ds) != f->c->rows ||
        GDALGetRasterCount(sc->ds) < 1) {
        snprintf(err->msg, sizeof err->msg, "%s: changed since the mosaic was opened",
                 f->c->file);
        GDALClose(sc->ds);
        sc->ds = NULL;
        return -1;
    }
    sc->srs = GDALGetSpatialRef(sc->ds);
    memcpy(sc->gt, f->gt, sizeof sc->gt);
    sc->direct = f->direct;
    return 0;
}

/* The raw posts (NaN for voids) of the mosaic's rows wr0 .. wr0 + H - 1 and
 * columns wc0 .. wc0 + W - 1 (row 0 south) into z, the first file by name
 * keeping a post, as the assembled mosaic places them. With ty, the posts
 * of the cell (ci, cj) owns are tallied as ter_mosaic_load reports them. */
static int read_window(const ter_tiles *t, int wr0, int wc0, int W, int H, float *z,
                       int16_t *owner, tally *ty, int ci, int cj, ter_error *err)
{
    if (ty)
        ty->bad = -1;
    for (long k = 0; k < (long)W * H; k++)
        z[k] = NAN, owner[k] = 0;
    int or0 = 0, or1 = -1, oc0 = 0, oc1 = -1;
    if (ty) {
        cell_rows(t, ci, &or0, &or1);
        cell_cols(t, cj, &oc0, &oc1);
    }
    /* north-up rows of the window */
    const int gy0 = t->R - 1 - (wr0 + H - 1), gy1 = t->R - 1 - wr0;
    for (int i = 0; i < t->n; i++) {
        const tile *f = &t->t[i];
        if (f->c->failed)
            continue;
        const int x0 = imax(wc0, f->fc0), x1 = imin(wc0 + W - 1, f->fc0 + f->fw - 1);
        const int y0 = imax(gy0, f->fr0), y1 = imin(gy1, f->fr0 + f->fh - 1);
        if (x0 > x1 || y0 > y1)
            continue;
        const int ww = x1 - x0 + 1, hh = y1 - y0 + 1;
        float *buf = malloc((size_t)ww * (size_t)hh * sizeof *buf);
        ter__mosaic_src sc;
        if (!buf) {
            snprintf(err->msg, sizeof err->msg, "out of memory");
            return -1;
        }
        if (reopen(t, f, &sc, err) != 0) {
            free(buf);
            if (ty)
                ty->bad = i;
            return -1;
        }
        const int rc = f->direct ? ter__mosaic_read_direct(&sc, f->c, x0 - f->fc0, y0 - f->fr0,
                                                            ww, hh, buf)
                                 : ter__mosaic_read_warped(&sc, t->mgt, t->msrs, f->fc0, f->fr0,
                                                           f->fw, f->fh, x0 - f->fc0,
                                                           y0 - f->fr0, ww, hh, buf);
        if (rc != 0) {
            const char *m = CPLGetLastErrorMsg();
            snprintf(err->msg, sizeof err->msg, "%s: %s", f->c->file,
                     m && *m ? m : "read failed");
        }
        GDALClose(sc.ds);
        if (rc != 0) {
            free(buf);
            if (ty)
                ty->bad = i;
            return -1;
        }
        for (int y = 0; y < hh; y++) {
            const int r = t->R - 1 - (y0 + y); /* row 0 south */
            const int owned_r = r >= or0 && r <= or1;
            for (int x = 0; x < ww; x++) {
                const float v = buf[(long)y * ww + x];
                if (!isfinite(v))
                    continue;
                const int c = x0 + x;
                const long k = (long)(r - wr0) * W + (c - wc0);
                if (owner[k]) {
                    if (owned_r && c >= oc0 && c <= oc1) {
                        ter_mosaic_report *rep = ty->rep;
                        rep->overlap_posts++;
                        const double d = fabs((double)z[k] - (double)v);
                        if (d > rep->overlap_max_diff)
                            rep->overlap_max_diff = d;
                        ty->pair[(long)(owner[k] - 1) * t->n + i] = 1;
                    }
                    continue;
                }
                z[k] = v;
                owner[k] = (int16_t)(i + 1);
            }
        }
        free(buf);
    }
    if (ty)
        for (int r = or0; r <= or1; r++)
            for (int c = oc0; c <= oc1; c++) {
                const long k = (long)(r - wr0) * W + (c - wc0);
                if (!owner[k])
                    ty->rep->gap_posts++;
                else
                    ty->valid++;
            }
    return 0;
}

/* The coarse summary at mosaic post (r, c), bilinear. */
static float coarse_at(const ter_tiles *t, int r, int c)
{
    const int S = TER_TILES_COARSE;
    int a = r / S, b = c / S;
    a = a > t->cr - 2 ? t->cr - 2 : a;
    b = b > t->cc - 2 ? t->cc - 2 : b;
    const int ra = a * S, rb = imin((a + 1) * S, t->R - 1);
    const int ca = b * S, cb = imin((b + 1) * S, t->C - 1);
    const double u = rb > ra ? (double)(r - ra) / (rb - ra) : 0;
    const double v = cb > ca ? (double)(c - ca) / (cb - ca) : 0;
    const float *q = t->coarse + (long)a * t->cc + b;
    const double z = (1 - u) * ((1 - v) * q[0] + v * q[1]) +
                     u * ((1 - v) * q[t->cc] + v * q[t->cc + 1]);
    return (float)z;
}

/* The window around cell (ci, cj): rows and columns within the mosaic. */
static void window_of(const ter_tiles *t, int ci, int cj, int *wr0, int *wc0, int *W, int *H)
{
    const int n = t->cell_posts, M = TER_TILES_MARGIN;
    const int r0 = imax(ci * (n - 1) - M, 0), r1 = imin(ci * (n - 1) + n - 1 + M, t->R - 1);
    const int c0 = imax(cj * (n - 1) - M, 0), c1 = imin(cj * (n - 1) + n - 1 + M, t->C - 1);
    *wr0 = r0, *wc0 = c0, *W = c1 - c0 + 1, *H = r1 - r0 + 1;
}

/* Hygiene on a window: the fill to TER_TILES_FILL_REACH passes, the coarse
 * summary beyond (when it is built; otherwise returns 1: come back once it
 * is), spikes, land, normals. */
static int finish_window(const ter_tiles *t, ter_grid *w, int wr0, int wc0)
{
    ter__fill_voids(w, TER_TILES_FILL_REACH);
    int beyond = 0;
    for (long k = 0; k < (long)w->cols * w->rows && !beyond; k++)
        beyond = !isfinite(w->elev[k]);
    if (beyond) {
        if (!t->coarse)
            return 1;
        for (int r = 0; r < w->rows; r++)
            for (int c = 0; c < w->cols; c++) {
                float *z = &w->elev[(long)r * w->cols + c];
                if (!isfinite(*z))
                    *z = coarse_at(t, wr0 + r, wc0 + c);
            }
    }
    ter__fix_spikes(w);
    ter__finish_range(w);
    ter__compute_normals(w, 0, w->rows);
    return 0;
}

/* Cell (ci, cj): its window read, finished and cropped into out (n x n,
 * posts beyond the mosaic repeating its edge, as the worlds' cells do).
 * Returns 0, 1 when it needs the coarse summary not yet built, -1 on an
 * error (err). */
static int make_cell(const ter_tiles *t, int ci, int cj, ter_grid *out, tally *ty,
                     ter_error *err)
{
    int wr0, wc0, W, H;
    window_of(t, ci, cj, &wr0, &wc0, &W, &H);
    ter_grid w;
    int16_t *owner = malloc((size_t)W * (size_t)H * sizeof *owner);
    if (!owner || ter_grid_create(&w, W, H, t->hdr.dx, t->hdr.dy) != TER_OK) {
        free(owner);
        snprintf(err->msg, sizeof err->msg, "out of memory for a %d x %d window", W, H);
        return -1;
    }
    int rc = read_window(t, wr0, wc0, W, H, w.elev, owner, ty, ci, cj, err);
    free(owner);
    if (rc == 0)
        rc = finish_window(t, &w, wr0, wc0);
    if (rc == 0) {
        const int n = t->cell_posts;
        if (ter_grid_create(out, n, n, t->hdr.dx, t->hdr.dy) != TER_OK) {
            snprintf(err->msg, sizeof err->msg, "out of memory for a %d x %d cell", n, n);
            rc = -1;
        } else {
            for (int r = 0; r < n; r++) {
                const int sr = imin(ci * (n - 1) + r, t->R - 1) - wr0;
                for (int c = 0; c < n; c++) {
                    const int sc = imin(cj * (n - 1) + c, t->C - 1) - wc0;
                    const long i = (long)sr * W + sc, o = (long)r * n + c;
                    out->elev[o] = w.elev[i];
                    out->nrm[2 * o] = w.nrm[2 * i];
                    out->nrm[2 * o + 1] = w.nrm[2 * i + 1];
                    out->flags[o] = w.flags[i];
                }
            }
            out->x0 = t->hdr.x0 + (double)ci * (n - 1) * t->hdr.dy;
            out->y0 = t->hdr.y0 + (double)cj * (n - 1) * t->hdr.dx;
            out->emin = t->hdr.emin;
            out->emax = t->hdr.emax;
            out->geo = t->hdr.geo;
            snprintf(out->report.format, sizeof out->report.format, "mosaic cell");
        }
    }
    ter_grid_free(&w);
    return rc;
}

int ter_tiles_load_cell(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    const ter_tiles *t = user;
    memset(out, 0, sizeof *out);
    CPLPushErrorHandler(CPLQuietErrorHandler);
    const int rc = make_cell(t, ci, cj, out, NULL, err);
    CPLPopErrorHandler();
    if (rc != 0) {
        ter_grid_free(out);
        if (rc > 0)
            snprintf(err->msg, sizeof err->msg, "no coarse summary");
        return 1;
    }
    return 0;
}

/* The cell's contribution to the summaries: its blocks' least depths, the
 * counts and range over the posts it owns. */
static void summarise(ter_tiles *t, int ci, int cj, const ter_grid *g, int off_r, int off_c)
{
    const int n = t->cell_posts, B = TER_TILES_BLOCK;
    int r0, r1, c0, c1;
    cell_rows(t, ci, &r0, &r1);
    cell_cols(t, cj, &c0, &c1);
    ter_report *rp = &t->hdr.report;
    for (int r = r0; r <= r1; r++)
        for (int c = c0; c <= c1; c++) {
            const long k = (long)(r - off_r) * g->cols + (c - off_c);
            const float z = g->elev[k];
            t->hdr.emin = z < t->hdr.emin ? z : t->hdr.emin;
            t->hdr.emax = z > t->hdr.emax ? z : t->hdr.emax;
            rp->voids_filled += (g->flags[k] & TER_POST_FILLED) != 0;
            rp->spikes_fixed += (g->flags[k] & TER_POST_SPIKE) != 0;
            rp->land_posts += z > 0.0f;
        }
    /* blocks of B cells whose posts all lie in this cell (n - 1 is a
     * multiple of B) */
    for (int bi = r0 / B; bi < t->brows[0] && bi * B < r0 + n - 1; bi++)
        for (int bj = c0 / B; bj < t->bcols[0] && bj * B < c0 + n - 1; bj++) {
            const int pr1 = imin((bi + 1) * B, t->R - 1), pc1 = imin((bj + 1) * B, t->C - 1);
            float emax = -INFINITY;
            for (int r = bi * B; r <= pr1; r++)
                for (int c = bj * B; c <= pc1; c++) {
                    const float z = g->elev[(long)(r - off_r) * g->cols + (c - off_c)];
                    emax = z > emax ? z : emax;
                }
            t->bmin[0][(long)bi * t->bcols[0] + bj] = -emax;
        }
}

static ter_status build_pyramid_levels(ter_tiles *t)
{
    for (int k = 1; k < TER_SHALLOW_LEVELS; k++) {
        const int fr = t->brows[k - 1], fc = t->bcols[k - 1];
        if (fr == 1 && fc == 1)
            break;
        const int nr = (fr + 1) / 2, nc = (fc + 1) / 2;
        float *m = malloc((size_t)nr * (size_t)nc * sizeof *m);
        if (!m)
            return TER_ERR_NOMEM;
        for (int i = 0; i < nr; i++)
            for (int j = 0; j < nc; j++) {
                float d = INFINITY;
                for (int a = 2 * i; a <= 2 * i + 1 && a < fr; a++)
                    for (int b = 2 * j; b <= 2 * j + 1 && b < fc; b++)
                        d = fminf(d, t->bmin[k - 1][(long)a * fc + b]);
                m[(long)i * nc + j] = d;
            }
        t->bmin[k] = m;
        t->brows[k] = nr;
        t->bcols[k] = nc;
        t->levels = k + 1;
    }
    return TER_OK;
}

double ter_tiles_shallow_box(const ter_tiles *t, double xmin, double ymin, double xmax,
                             double ymax)
{
    if (!t || !(isfinite(xmin) && isfinite(ymin) && isfinite(xmax) && isfinite(ymax)))
        return -INFINITY;
    const ter_grid *g = &t->hdr;
    int r0 = ter__quad_of((xmin - g->x0) / g->dy, g->rows);
    int r1 = ter__quad_of((xmax - g->x0) / g->dy, g->rows);
    int c0 = ter__quad_of((ymin - g->y0) / g->dx, g->cols);
    int c1 = ter__quad_of((ymax - g->y0) / g->dx, g->cols);
    if (r1 < r0) {
        const int s = r0;
        r0 = r1, r1 = s;
    }
    if (c1 < c0) {
        const int s = c0;
        c0 = c1, c1 = s;
    }
    /* blocks of B << k cells: the finest level that covers the box two by two */
    const int B = TER_TILES_BLOCK;
    r0 /= B, r1 /= B, c0 /= B, c1 /= B;
    int k = 0;
    while (k + 1 < t->levels && ((r1 >> k) - (r0 >> k) > 1 || (c1 >> k) - (c0 >> k) > 1))
        k++;
    float d = INFINITY;
    for (int a = r0 >> k; a <= r1 >> k; a++)
        for (int b = c0 >> k; b <= c1 >> k; b++)
            d = fminf(d, t->bmin[k][(long)a * t->bcols[k] + b]);
    return d;
}

size_t ter_tiles_index_bytes(const ter_tiles *t)
{
    if (!t)
        return 0;
    size_t b = sizeof *t + (size_t)t->n * (sizeof(tile) + sizeof(ter_mosaic_cell));
    b += (size_t)t->cr * (size_t)t->cc * sizeof(float);
    for (int k = 0; k < t->levels; k++)
        b += (size_t)t->brows[k] * (size_t)t->bcols[k] * sizeof(float);
    return b;
}

void ter_tiles_close(ter_tiles *t)
{
    if (!t)
        return;
    free(t->t);
    ter_mosaic_report_free(&t->rep);
    if (t->msrs)
        OSRDestroySpatialReference(t->msrs);
    free(t->coarse);
    for (int k = 0; k < TER_SHALLOW_LEVELS; k++)
        free(t->bmin[k]);
    free(t);
}

/* The index: every file opened for its size, georeference and CRS (no
 * data read), placed on the lattice; then closed. */
static ter_status index_files(ter_tiles *t, const char *dir, ter_error *err)
{
    char **names = NULL;
    int n = 0;
    ter_status s = ter__mosaic_list(dir, &names, &n, &t->rep.skipped_files, err);
    if (s != TER_OK)
        return s;
    t->rep.cells = calloc((size_t)n, sizeof *t->rep.cells);
    ter__mosaic_src *srcs = calloc((size_t)n, sizeof *srcs);
    t->t = calloc((size_t)n, sizeof *t->t);
    if (!t->rep.cells || !srcs || !t->t) {
        s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
        goto out;
    }
    t->rep.cell_count = t->n = n;
    ter__mosaic_job j = {dir, names, n, srcs, &t->rep, err};
    int ref;
    if ((s = ter__mosaic_open_all(&j, &ref)) != TER_OK)
        goto out;
    if ((s = ter__mosaic_lattice(&j, ref, t->mgt, &t->C, &t->R, TER_MAX_POSTS)) != TER_OK)
        goto out;
    if (srcs[ref].srs)
        t->msrs = OSRClone(srcs[ref].srs);
    for (int i = 0; i < n; i++) {
        tile *f = &t->t[i];
        f->c = &t->rep.cells[i];
        if (f->c->failed || !srcs[i].ds)
            continue;
        memcpy(f->gt, srcs[i].gt, sizeof f->gt);
        f->direct = srcs[i].direct;
        ter__mosaic_footprint(&srcs[i], f->c, t->mgt, t->C, t->R, &f->fc0, &f->fr0, &f->fw,
                              &f->fh);
        f->c->col0 = f->fc0;
        f->c->row0 = t->R - (f->fr0 + f->fh); /* reported with row 0 south */
    }
    /* the header: what the assembled grid's georeference step gives */
    char label[4200];
    snprintf(label, sizeof label, "tiles:%s", dir);
    t->hdr.cols = t->C;
    t->hdr.rows = t->R;
    s = ter__georef_from_gdal(srcs[ref].ds, t->mgt, t->C, t->R, label, &t->hdr, err);
out:
    ter__mosaic_close_all(names, srcs, n);
    return s;
}

static ter_status alloc_summaries(ter_tiles *t, const char *dir, ter_error *err)
{
    const int S = TER_TILES_COARSE, B = TER_TILES_BLOCK;
    t->cr = (t->R - 2) / S + 2;
    t->cc = (t->C - 2) / S + 2;
    t->brows[0] = (t->R - 2) / B + 1;
    t->bcols[0] = (t->C - 2) / B + 1;
    t->levels = 1;
    t->bmin[0] = malloc((size_t)t->brows[0] * (size_t)t->bcols[0] * sizeof(float));
    if (!t->bmin[0])
        return ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
    return TER_OK;
}

/* Back to the state after the index, keeping the files marked failed. */
static ter_status reset_summaries(ter_tiles *t, const char *dir, ter_error *err)
{
    ter_mosaic_report *r = &t->rep;
    r->overlap_posts = r->gap_posts = 0;
    r->overlap_pairs = 0;
    r->overlap_max_diff = 0;
    memset(&t->hdr.report, 0, sizeof t->hdr.report);
    free(t->coarse);
    t->coarse = NULL;
    for (int k = 0; k < TER_SHALLOW_LEVELS; k++) {
        free(t->bmin[k]);
        t->bmin[k] = NULL;
    }
    int live = 0;
    for (int i = 0; i < t->n; i++)
        live += !t->t[i].c->failed;
    if (!live)
        return ter__err(err, TER_ERR_FORMAT, "tiles:%s: no cell could be read", dir);
    return alloc_summaries(t, dir, err);
}

/* The coarse summary from the raw posts on its lattice, its voids filled
 * by the full diffusion (a small grid). */
static ter_status build_coarse(ter_tiles *t, const float *samples, const char *dir,
                               ter_error *err)
{
    ter_grid g;
    if (ter_grid_create(&g, t->cc, t->cr, 1, 1) != TER_OK)
        return ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
    memcpy(g.elev, samples, (size_t)t->cr * (size_t)t->cc * sizeof(float));
    ter__fill_voids(&g, INT_MAX);
    t->coarse = g.elev;
    g.elev = NULL;
    ter_grid_free(&g);
    return TER_OK;
}

/* The streaming pass: every cell read once (its window only), tallied and
 * summarised; cells whose voids reach beyond the fill wait for the coarse
 * summary, built from this pass's samples, and are made again then. */
static ter_status stream_cells(ter_tiles *t, const char *dir, ter_error *err)
{
    const int S = TER_TILES_COARSE;
    tally ty = {&t->rep, calloc((size_t)t->n * (size_t)t->n, 1), 0, -1};
    float *samples = malloc((size_t)t->cr * (size_t)t->cc * sizeof *samples);
    unsigned char *deferred = calloc((size_t)t->cells_north * (size_t)t->cells_east, 1);
    ter_status s = TER_OK;
    if (!ty.pair || !samples || !deferred) {
        s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
        goto out;
    }
    for (long k = 0; k < (long)t->cr * t->cc; k++)
        samples[k] = NAN;
    t->hdr.emin = INFINITY;
    t->hdr.emax = -INFINITY;
    int ndefer = 0;
    /* one window's buffers, reused from cell to cell */
    const int maxw = t->cell_posts + 2 * TER_TILES_MARGIN;
    ter_grid w;
    int16_t *owner = malloc((size_t)maxw * (size_t)maxw * sizeof *owner);
    if (!owner || ter_grid_create(&w, maxw, maxw, t->hdr.dx, t->hdr.dy) != TER_OK) {
        free(owner);
        s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
        goto out;
    }
    for (int ci = 0; ci < t->cells_north && s == TER_OK; ci++)
        for (int cj = 0; cj < t->cells_east && s == TER_OK; cj++) {
            int wr0, wc0, W, H;
            window_of(t, ci, cj, &wr0, &wc0, &W, &H);
            w.cols = W, w.rows = H;
            memset(w.flags, 0, (size_t)W * (size_t)H);
            ter_error e;
            int rc = read_window(t, wr0, wc0, W, H, w.elev, owner, &ty, ci, cj, &e);
            if (rc != 0) {
                s = ter__err(err, TER_ERR_FORMAT, "tiles:%s: %s", dir, e.msg);
                if (ty.bad >= 0) { /* that file is left out, as at the index: start again */
                    ter_mosaic_cell *c = t->t[ty.bad].c;
                    c->failed = true;
                    const char *why = strchr(e.msg, ':');
                    snprintf(c->error, sizeof c->error, "%.250s", why && why[1] ? why + 2 : e.msg);
                    t->rep.failed_count++;
                    s = TER_ERR_IO;
                }
                break;
            }
            int r0, r1, c0, c1;
            cell_rows(t, ci, &r0, &r1);
            cell_cols(t, cj, &c0, &c1);
            for (int a = (r0 + S - 1) / S; a < t->cr; a++) {
                const int r = imin(a * S, t->R - 1);
                if (r > r1)
                    break;
                for (int b = (c0 + S - 1) / S; b < t->cc; b++) {
                    const int c = imin(b * S, t->C - 1);
                    if (c > c1)
                        break;
                    samples[(long)a * t->cc + b] = w.elev[(long)(r - wr0) * W + (c - wc0)];
                }
            }
            /* the final cell now, unless its voids reach beyond the fill */
            if (finish_window(t, &w, wr0, wc0) == 0) {
                summarise(t, ci, cj, &w, wr0, wc0);
            } else {
                deferred[(long)ci * t->cells_east + cj] = 1;
                ndefer++;
            }
        }
    w.cols = w.rows = maxw;
    ter_grid_free(&w);
    free(owner);
    if (s != TER_OK)
        goto out;
    if (ty.valid * TER_MIN_VALID_DIVISOR < (long)t->C * t->R) {
        s = ter__err(err, TER_ERR_FORMAT, "tiles:%s: only %ld of %ld posts hold data", dir,
                     ty.valid, (long)t->C * t->R);
        goto out;
    }
    if ((s = build_coarse(t, samples, dir, err)) != TER_OK)
        goto out;
    for (int ci = 0; ci < t->cells_north && ndefer; ci++)
        for (int cj = 0; cj < t->cells_east; cj++) {
            if (!deferred[(long)ci * t->cells_east + cj])
                continue;
            ter_grid cell;
            ter_error e;
            if (make_cell(t, ci, cj, &cell, NULL, &e) != 0) {
                s = ter__err(err, TER_ERR_FORMAT, "tiles:%s: %s", dir, e.msg);
                goto out;
            }
            int r0, c0, o;
            cell_rows(t, ci, &r0, &o);
            cell_cols(t, cj, &c0, &o);
            summarise(t, ci, cj, &cell, r0, c0);
            ter_grid_free(&cell);
        }
    for (long k = 0; k < (long)t->n * t->n; k++)
        t->rep.overlap_pairs += ty.pair[k];
    t->hdr.report.void_passes = ndefer ? TER_TILES_FILL_REACH + 1 : 0;
    s = build_pyramid_levels(t);
    if (s != TER_OK)
        ter__err(err, s, "tiles:%s: out of memory", dir);
out:
    free(ty.pair);
    free(samples);
    free(deferred);
    return s;
}

ter_status ter_tiles_open(ter_tiles **out, const char *dir, int cell_posts, ter_grid *header,
                          ter_mosaic_report *rep, ter_error *err)
{
    *out = NULL;
    memset(header, 0, sizeof *header);
    if (rep)
        memset(rep, 0, sizeof *rep);
    if (cell_posts < 3 || (cell_posts - 1) % TER_TILES_BLOCK != 0)
        return ter__err(err, TER_ERR_ARG, "tiles:%s: cells of %d posts (1 + a multiple of %d)",
                        dir, cell_posts, TER_TILES_BLOCK);
    ter_tiles *t = calloc(1, sizeof *t);
    if (!t)
        return ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
    snprintf(t->dir, sizeof t->dir, "%s", dir);
    t->cell_posts = cell_posts;
    GDALAllRegister();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    ter_status s = index_files(t, dir, err);
    if (s == TER_OK) {
        t->cells_north = (t->R - 2) / (cell_posts - 1) + 1;
        t->cells_east = (t->C - 2) / (cell_posts - 1) + 1;
        s = alloc_summaries(t, dir, err);
    }
    /* a file that opened but cannot be read is left out and the pass made
     * again without it (at most once a file) */
    for (int tries = 0; s == TER_OK && tries <= t->n; tries++) {
        if ((s = stream_cells(t, dir, err)) != TER_ERR_IO)
            break;
        s = reset_summaries(t, dir, err);
    }
    if (s == TER_ERR_IO)
        s = TER_ERR_FORMAT;
    CPLPopErrorHandler();
    if (s != TER_OK) {
        ter_tiles_close(t);
        return s;
    }
    snprintf(t->hdr.report.format, sizeof t->hdr.report.format, "mosaic");
    t->hdr.report.flipped = true; /* the lattice is stored north row first */
    *header = t->hdr;
    if (rep) {
        *rep = t->rep;
        rep->cells = malloc((size_t)t->n * sizeof *rep->cells);
        if (rep->cells)
            memcpy(rep->cells, t->rep.cells, (size_t)t->n * sizeof *rep->cells);
        else
            rep->cell_count = 0;
    }
    *out = t;
    return TER_OK;
}

/* ------------------------------------------------- one mesh's region */

/* One axis of the region a VTRA mesh reads. The builder (ter_vtra.c)
 * places its outer block of 2 r0 posts at step S = max_res 2^(L-1) by the
 * observer's post coordinate f = (x - x0) / d, clamped to [r0 S, (bmax +
 * r0) S], bmax = (n - 1) / S - (2 r0 - 1) (the whole axis when bmax < 0),
 * at lround(f / S) - r0, and every level's block lies inside it; a
 * vertex's stencil reaches at most 1.5 S beyond its block. So the posts
 * from (m - r0 - 3) S to (m + r0 + 3) S, m = floor(clamped f / S), clipped
 * to the axis, hold every post the mesh reads, and with that first post lo
 * a multiple of S the builder places the same blocks on the region (shifted
 * by lo / S outer steps) provided it sees the post coordinate f - lo
 * exactly. */
typedef struct axis_plan {
    long lo, hi;  /* posts of the axis in the region */
    double base;  /* the region's x0 (or y0) */
    double coord; /* the observer for the builder, in the region's frame */
} axis_plan;

/* A value v with v / d == q exactly (the division the builder does on a
 * frame whose origin is 0), searched from q d; 0 when none is near. */
static int exact_metres(double q, double d, double *v)
{
    double c = q * d;
    for (int k = 0; k < 64 && isfinite(c); k++) {
        const double r = c / d;
        if (r == q) {
            *v = c;
            return 1;
        }
        c = nextafter(c, r < q ? INFINITY : -INFINITY);
    }
    return 0;
}

static void plan_axis(long n, double x, double x0, double d, long S, long r0, axis_plan *a)
{
    const double f = (x - x0) / d; /* as ter_vtra_build computes it */
    const long bmax = (n - 1) / S - (2 * r0 - 1);
    a->lo = 0, a->hi = n - 1, a->base = x0, a->coord = x;
    if (bmax < 0)
        return; /* a clipped mesh: the whole axis, in the mosaic's own frame */
    const double A = (double)r0 * S, B = (double)(bmax + r0) * S;
    const double fc = f < A ? A : (f > B ? B : f);
    const long m = (long)floor(fc / (double)S);
    long lo = (m - r0 - 3) * S;
    a->hi = (m + r0 + 3) * S < n - 1 ? (m + r0 + 3) * S : n - 1;
    /* the frame: origin 0 and an observer whose quotient is exactly
     * fc - lo (exact: lo is a whole number below fc); where no double gives
     * that quotient the region grows by S and tries again, down to the
     * mosaic's own frame at lo = 0 */
    for (; lo > 0; lo -= S) {
        double v;
        if (exact_metres(fc - (double)lo, d, &v)) {
            a->lo = lo, a->base = 0, a->coord = v;
            return;
        }
    }
}

ter_status ter_tiles_mesh_region(const ter_tiles *t, const ter_vtra_params *p, double x,
                                 double y, long max_posts, ter_tiles_region *out,
                                 ter_error *err)
{
    memset(out, 0, sizeof *out);
    size_t nv, nt, nb;
    if (!t || !p || !(isfinite(x) && isfinite(y)) || ter_vtra_capacity(p, &nv, &nt, &nb) != TER_OK)
        return ter__err(err, TER_ERR_ARG, "tiles:%s: bad mesh parameters", t ? t->dir : "");
    const long S = (long)p->max_res << (p->levels - 1), r0 = p->horizon / S;
    const ter_grid *h = &t->hdr;
    axis_plan ar, ac;
    plan_axis(t->R, x, h->x0, h->dy, S, r0, &ar);
    plan_axis(t->C, y, h->y0, h->dx, S, r0, &ac);
    const long rows = ar.hi - ar.lo + 1, cols = ac.hi - ac.lo + 1;
    if ((double)rows * (double)cols > (double)max_posts)
        return ter__err(err, TER_ERR_CAPACITY,
                        "tiles:%s: the mesh at %g, %g reads %ld x %ld posts of the mosaic, "
                        "beyond the limit of %ld posts (a smaller horizon or max-res)",
                        t->dir, x, y, cols, rows, max_posts);
    ter_grid *g = &out->grid;
    if (ter_grid_create(g, (int)cols, (int)rows, h->dx, h->dy) != TER_OK)
        return ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory for %ld x %ld posts",
                        t->dir, cols, rows);
    /* every cell the region touches, made as the pager's loader makes it,
     * one at a time; shared edge posts are the same in both cells */
    const int n = t->cell_posts;
    CPLPushErrorHandler(CPLQuietErrorHandler);
    ter_status s = TER_OK;
    for (long ci = ar.lo / (n - 1); ci <= ar.hi / (n - 1) && ci < t->cells_north && s == TER_OK;
         ci++)
        for (long cj = ac.lo / (n - 1); cj <= ac.hi / (n - 1) && cj < t->cells_east; cj++) {
            ter_grid cell;
            ter_error e;
            e.msg[0] = '\0';
            if (make_cell(t, (int)ci, (int)cj, &cell, NULL, &e) != 0) {
                s = ter__err(err, TER_ERR_IO, "tiles:%s: cell %ld,%ld: %s", t->dir, ci, cj,
                             e.msg[0] ? e.msg : "cannot be made");
                break;
            }
            const long pr0 = ci * (n - 1), pc0 = cj * (n - 1);
            const long r_lo = pr0 > ar.lo ? pr0 : ar.lo, r_hi = pr0 + n - 1 < ar.hi ? pr0 + n - 1 : ar.hi;
            const long c_lo = pc0 > ac.lo ? pc0 : ac.lo, c_hi = pc0 + n - 1 < ac.hi ? pc0 + n - 1 : ac.hi;
            for (long r = r_lo; r <= r_hi; r++) {
                const long i = (r - pr0) * n + (c_lo - pc0), o = (r - ar.lo) * cols + (c_lo - ac.lo);
                const size_t k = (size_t)(c_hi - c_lo + 1);
                memcpy(g->elev + o, cell.elev + i, k * sizeof *g->elev);
                memcpy(g->nrm + 2 * o, cell.nrm + 2 * i, 2 * k * sizeof *g->nrm);
                memcpy(g->flags + o, cell.flags + i, k);
            }
            ter_grid_free(&cell);
        }
    CPLPopErrorHandler();
    if (s != TER_OK) {
        ter_grid_free(g);
        return s;
    }
    g->x0 = ar.base;
    g->y0 = ac.base;
    g->geo = h->geo;
    g->report = h->report;
    snprintf(g->report.format, sizeof g->report.format, "mosaic region");
    ter__finish_range(g);
    out->row0 = (int)ar.lo;
    out->col0 = (int)ac.lo;
    out->x = ar.coord;
    out->y = ac.coord;
    /* the camera: the caller's point in this frame (the culling test only) */
    out->cam_x = ar.lo == 0 ? x : ((x - h->x0) / h->dy - (double)ar.lo) * h->dy;
    out->cam_y = ac.lo == 0 ? y : ((y - h->y0) / h->dx - (double)ac.lo) * h->dx;
    /* the floor under the caller's point as ter_depth_normal(mosaic, x, y,
     * NULL) gives it: the same quad and fractions (the clamped point lies in
     * the region) */
    double fr, fc;
    int r, c;
    ter_cell_coords(h, x, y, &fr, &fc, &r, &c);
    out->depth = ter__bilinear_at(g, r - (int)ar.lo, c - (int)ac.lo, fr - r, fc - c, NULL);
    return TER_OK;
}

int ter_tiles_cells(const ter_tiles *t, int *north, int *east)
{
    *north = t->cells_north;
    *east = t->cells_east;
    return t->cell_posts;
}

#endif
