/* SPDX-License-Identifier: MIT
 * ter_mosaic.c: a world of many cells, "tiles:DIR" (see ter.h). The cells
 * are placed on the lattice of the first cell by name, in its CRS: a cell in
 * that CRS whose posts fall on that lattice is copied post for post (so a
 * mosaic cut from one grid gives that grid back exactly, seams included);
 * any other is reprojected by GDAL's warper, bilinear, onto the lattice.
 * The mosaic is then one ordinary grid (ter__grid_from_gdal: georeference,
 * metres, hygiene, normals), which every query, the dynamics' floor and the
 * VTRA meshes use alike. */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* DT_DIR */
#endif
#include "ter.h"
#include "ter_internal.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#ifdef AUVSIM_HAVE_GDAL
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdalwarper.h>
#include <ogr_srs_api.h>
#pragma GCC diagnostic pop
#include "ter_mosaic_internal.h"
#endif

void ter_mosaic_report_free(ter_mosaic_report *rep)
{
    if (!rep)
        return;
    free(rep->cells);
    rep->cells = NULL;
    rep->cell_count = 0;
}

#ifndef AUVSIM_HAVE_GDAL

ter_status ter_mosaic_load(ter_grid *g, const char *dir, ter_mosaic_report *rep, ter_error *err)
{
    memset(g, 0, sizeof *g);
    if (rep)
        memset(rep, 0, sizeof *rep);
    return ter__err(err, TER_ERR_UNSUPPORTED,
                    "tiles:%s: a mosaic of cells needs GDAL, and auvsim was built without it",
                    dir);
}

#else

/* Sidecars and GDAL's own files: never cells. */
static int is_sidecar(const char *name)
{
    static const char *const ext[] = {".prj", ".hdr", ".aux.xml", ".ovr", ".tfw", ".xml",
                                      ".md", ".txt", ".json", ".wld", ".msk"};
    if (name[0] == '.')
        return 1;
    const size_t n = strlen(name);
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++) {
        const size_t k = strlen(ext[i]);
        if (n >= k && strcasecmp(name + n - k, ext[i]) == 0)
            return 1;
    }
    return 0;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The regular files of dir that may be cells, sorted by name. */
int ter__mosaic_list(const char *dir, char ***names, int *count, int *skipped, ter_error *err)
{
    DIR *d = opendir(dir);
    if (!d)
        return ter__err(err, TER_ERR_IO, "tiles:%s: not a readable directory", dir);
    int n = 0, cap = 0;
    char **v = NULL;
    struct dirent *e;
    ter_status s = TER_OK;
    while ((e = readdir(d)) != NULL) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (is_sidecar(e->d_name)) {
            if (e->d_name[0] != '.')
                (*skipped)++;
            continue;
        }
        if (n == TER_MOSAIC_MAX_CELLS) {
            s = ter__err(err, TER_ERR_CAPACITY, "tiles:%s: more than %d cells", dir,
                         TER_MOSAIC_MAX_CELLS);
            break;
        }
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **nv = realloc(v, (size_t)cap * sizeof *nv);
            if (!nv) {
                s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
                break;
            }
            v = nv;
        }
        if (!(v[n] = strdup(e->d_name))) {
            s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
            break;
        }
        n++;
    }
    closedir(d);
    if (s == TER_OK && n == 0)
        s = ter__err(err, TER_ERR_FORMAT, "tiles:%s: no grid files in the directory", dir);
    if (s != TER_OK) {
        for (int i = 0; i < n; i++)
            free(v[i]);
        free(v);
        return s;
    }
    qsort(v, (size_t)n, sizeof *v, by_name);
    *names = v;
    *count = n;
    return TER_OK;
}

typedef ter__mosaic_src src;

/* The listing's names and the opened cells (srcs may be NULL), closed and
 * freed. */
void ter__mosaic_close_all(char **names, ter__mosaic_src *srcs, int n)
{
    for (int i = 0; i < n; i++) {
        if (srcs && srcs[i].ds)
            GDALClose(srcs[i].ds);
        free(names[i]);
    }
    free(names);
    free(srcs);
}

static void one_line(char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20)
            *s = ' ';
}

static void fail_cell(ter_mosaic_cell *c, const char *why)
{
    c->failed = true;
    snprintf(c->error, sizeof c->error, "%s", why && *why ? why : "not a readable raster");
    one_line(c->error);
}

static void crs_label(OGRSpatialReferenceH srs, char *buf, size_t size)
{
    if (!srs) {
        snprintf(buf, size, "none");
        return;
    }
    const char *nm = OSRGetName(srs);
    const char *auth = OSRGetAuthorityName(srs, NULL), *code = OSRGetAuthorityCode(srs, NULL);
    if (auth && code)
        snprintf(buf, size, "%s:%s %s", auth, code, nm ? nm : "");
    else
        snprintf(buf, size, "%s", nm ? nm : "unnamed");
}

/* Open one cell: a raster of one band, not rotated. */
static int open_cell(const char *dir, ter_mosaic_cell *c, src *sc)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, c->file);
    CPLErrorReset();
    sc->ds = ter__gdal_open(path); /* an ESRI ASCII cell as Float64 */
    if (!sc->ds) {
        fail_cell(c, CPLGetLastErrorMsg());
        return -1;
    }
    c->cols = GDALGetRasterXSize(sc->ds);
    c->rows = GDALGetRasterYSize(sc->ds);
    const char *drv = GDALGetDriverShortName(GDALGetDatasetDriver(sc->ds));
    snprintf(c->format, sizeof c->format, "%s", drv ? drv : "gdal");
    if (GDALGetRasterCount(sc->ds) < 1 || c->cols < 2 || c->rows < 2) {
        fail_cell(c, "no raster band of at least 2 x 2");
        return -1;
    }
    if (GDALGetGeoTransform(sc->ds, sc->gt) != CE_None) {
        fail_cell(c, "no georeference: a cell of a mosaic must say where it is");
        return -1;
    }
    for (int k = 0; k < 6; k++)
        if (!isfinite(sc->gt[k])) {
            fail_cell(c, "georeference is not finite");
            return -1;
        }
    if (sc->gt[2] != 0 || sc->gt[4] != 0 || sc->gt[1] == 0 || sc->gt[5] == 0) {
        fail_cell(c, "rotated or degenerate rasters are not supported");
        return -1;
    }
    sc->srs = GDALGetSpatialRef(sc->ds);
    crs_label(sc->srs, c->crs, sizeof c->crs);
    return 0;
}

static void extent_native(const double gt[6], int cols, int rows, double *w, double *s, double *e,
                          double *n)
{
    const double x1 = gt[0], x2 = gt[0] + cols * gt[1];
    const double y1 = gt[3], y2 = gt[3] + rows * gt[5];
    *w = fmin(x1, x2), *e = fmax(x1, x2), *s = fmin(y1, y2), *n = fmax(y1, y2);
}

/* The cell's extent in the mosaic CRS, from its densified edges. */
static int extent_in(OGRSpatialReferenceH from, OGRSpatialReferenceH to, const double gt[6],
                     int cols, int rows, double ext[4])
{
    OGRCoordinateTransformationH ct = OCTNewCoordinateTransformation(from, to);
    if (!ct)
        return -1;
    enum { K = 32 };
    double w, s, e, n;
    extent_native(gt, cols, rows, &w, &s, &e, &n);
    double xs[4 * K], ys[4 * K];
    for (int i = 0; i < K; i++) {
        const double f = (double)i / (K - 1);
        xs[i] = w + f * (e - w), ys[i] = s;
        xs[K + i] = w + f * (e - w), ys[K + i] = n;
        xs[2 * K + i] = w, ys[2 * K + i] = s + f * (n - s);
        xs[3 * K + i] = e, ys[3 * K + i] = s + f * (n - s);
    }
    int ok = OCTTransform(ct, 4 * K, xs, ys, NULL);
    OCTDestroyCoordinateTransformation(ct);
    if (!ok)
        return -1;
    ext[0] = ext[2] = xs[0], ext[1] = ext[3] = ys[0];
    for (int i = 0; i < 4 * K; i++) {
        if (!isfinite(xs[i]) || !isfinite(ys[i]))
            return -1;
        ext[0] = fmin(ext[0], xs[i]), ext[2] = fmax(ext[2], xs[i]);
        ext[1] = fmin(ext[1], ys[i]), ext[3] = fmax(ext[3], ys[i]);
    }
    return 0;
}

static int same_crs(OGRSpatialReferenceH a, OGRSpatialReferenceH b)
{
    if (!a || !b)
        return a == b;
    return OSRIsSame(a, b);
}

/* Whole number within a millionth. */
static int whole(double v, long *out)
{
    const double r = floor(v + 0.5);
    if (fabs(v - r) > 1e-6)
        return 0;
    *out = (long)r;
    return 1;
}

/* Posts (x, y) .. (x + ww - 1, y + hh - 1) of a direct cell's footprint in
 * the mosaic (north row first, west column first, whatever the file's
 * order) as NaN-for-void floats (nodata, DTED voids, non-finite). */
int ter__mosaic_read_direct(const src *sc, const ter_mosaic_cell *c, int x, int y, int ww, int hh,
                            float *buf)
{
    GDALRasterBandH b = GDALGetRasterBand(sc->ds, 1);
    const int fx = sc->gt[1] > 0 ? x : c->cols - x - ww, fy = sc->gt[5] < 0 ? y : c->rows - y - hh;
    if (GDALRasterIO(b, GF_Read, fx, fy, ww, hh, buf, ww, hh, GDT_Float32, 0, 0) != CE_None)
        return -1;
    int has_nd = 0;
    const double nd = GDALGetRasterNoDataValue(b, &has_nd);
    const int dted = strcmp(c->format, "DTED") == 0;
    for (long i = 0; i < (long)ww * hh; i++) {
        const float v = buf[i];
        if (!isfinite(v) || (has_nd && (double)v == (double)(float)nd) || (dted && v <= -32767.0f))
            buf[i] = NAN;
    }
    /* The mosaic is stored north row first, west column first; mirror a
     * cell stored south-up or east-to-west. */
    if (sc->gt[5] > 0)
        for (int a = 0, z = hh - 1; a < z; a++, z--)
            for (int q = 0; q < ww; q++) {
                const float t = buf[(long)a * ww + q];
                buf[(long)a * ww + q] = buf[(long)z * ww + q];
                buf[(long)z * ww + q] = t;
            }
    if (sc->gt[1] < 0)
        for (int a = 0; a < hh; a++)
            for (int l = 0, q = ww - 1; l < q; l++, q--) {
                const float t = buf[(long)a * ww + l];
                buf[(long)a * ww + l] = buf[(long)a * ww + q];
                buf[(long)a * ww + q] = t;
            }
    return 0;
}

/* A reprojected cell through a warped VRT onto its footprint (col0, row0,
 * w x h) of the mosaic's lattice (geotransform mgt, CRS msrs), bilinear,
 * the source's NoData honoured; posts (x, y) .. (x + ww - 1, y + hh - 1)
 * of that footprint are read (RasterIO: only the VRT blocks they touch are
 * warped), NaN where the cell does not reach. The footprint, not the
 * window read, fixes every post's value, so a post reads the same whether
 * the whole mosaic or one cell of the pager asks for it. */
int ter__mosaic_read_warped(const src *sc, const double mgt[6], OGRSpatialReferenceH msrs,
                            int col0, int row0, int w, int h, int x, int y, int ww, int hh,
                            float *buf)
{
    double gt[6] = {mgt[0] + col0 * mgt[1], mgt[1], 0, mgt[3] + row0 * mgt[5], 0, mgt[5]};
    char *wkt = NULL;
    if (msrs && OSRExportToWkt(msrs, &wkt) != OGRERR_NONE) {
        CPLFree(wkt);
        return -1;
    }
    char **topt = wkt ? CSLSetNameValue(NULL, "DST_SRS", wkt) : NULL;
    void *tr = GDALCreateGenImgProjTransformer2(sc->ds, NULL, topt);
    CSLDestroy(topt);
    CPLFree(wkt);
    if (!tr)
        return -1;
    GDALSetGenImgProjTransformerDstGeoTransform(tr, gt);
    GDALWarpOptions *wo = GDALCreateWarpOptions();
    wo->hSrcDS = sc->ds;
    wo->nBandCount = 1;
    wo->panSrcBands = CPLMalloc(sizeof(int));
    wo->panDstBands = CPLMalloc(sizeof(int));
    wo->panSrcBands[0] = wo->panDstBands[0] = 1;
    wo->eResampleAlg = GRA_Bilinear;
    wo->eWorkingDataType = GDT_Float32;
    int has_nd = 0;
    const double nd = GDALGetRasterNoDataValue(GDALGetRasterBand(sc->ds, 1), &has_nd);
    if (has_nd) {
        wo->padfSrcNoDataReal = CPLMalloc(sizeof(double));
        wo->padfSrcNoDataReal[0] = nd;
    }
    wo->padfDstNoDataReal = CPLMalloc(sizeof(double));
    wo->padfDstNoDataReal[0] = NAN;
    wo->papszWarpOptions = CSLSetNameValue(wo->papszWarpOptions, "INIT_DEST", "NO_DATA");
    wo->pTransformerArg = tr;
    wo->pfnTransformer = GDALGenImgProjTransform;
    /* The VRT takes the transformer (destroyed when it is closed). */
    GDALDatasetH vrt = GDALCreateWarpedVRT(sc->ds, w, h, gt, wo);
    GDALDestroyWarpOptions(wo);
    if (!vrt) {
        GDALDestroyGenImgProjTransformer(tr);
        return -1;
    }
    GDALRasterBandH vb = GDALGetRasterBand(vrt, 1);
    GDALSetRasterNoDataValue(vb, NAN);
    const int rc = GDALRasterIO(vb, GF_Read, x, y, ww, hh, buf, ww, hh, GDT_Float32, 0, 0) ==
                           CE_None
                       ? 0
                       : -1;
    GDALClose(vrt);
    for (long i = 0; rc == 0 && i < (long)ww * hh; i++)
        if (!isfinite(buf[i]))
            buf[i] = NAN;
    return rc;
}

/* Where cell sc lies on the mosaic's lattice (C x R posts, geotransform
 * mgt, north row first): its footprint's first post and size, clipped to
 * the mosaic for a reprojected cell (whose footprint is its extent and a
 * post beyond, for the bilinear reach). */
void ter__mosaic_footprint(const src *sc, const ter_mosaic_cell *c, const double mgt[6], int C,
                           int R, int *col0, int *row0, int *w, int *h)
{
    if (sc->direct) {
        long dc = 0, dr = 0;
        whole((sc->w - mgt[0]) / mgt[1], &dc);
        whole((mgt[3] - sc->n) / -mgt[5], &dr);
        *col0 = (int)dc, *row0 = (int)dr, *w = c->cols, *h = c->rows;
        return;
    }
    int x = (int)floor((sc->w - mgt[0]) / mgt[1]) - 1;
    int y = (int)floor((mgt[3] - sc->n) / -mgt[5]) - 1;
    int ww = (int)ceil((sc->e - sc->w) / mgt[1]) + 3;
    int hh = (int)ceil((sc->n - sc->s) / -mgt[5]) + 3;
    if (x < 0)
        ww += x, x = 0;
    if (y < 0)
        hh += y, y = 0;
    if (x + ww > C)
        ww = C - x;
    if (y + hh > R)
        hh = R - y;
    *col0 = x, *row0 = y, *w = ww, *h = hh;
}

/* Everything the merge keeps while it places the cells. */
typedef struct placing {
    int C, R;           /* the mosaic's posts (row 0 north, as GDAL stores it) */
    float *z;
    int16_t *owner;     /* cell index + 1, 0: no cell */
    unsigned char *pair; /* pair[a * n + b]: cells a and b overlap */
    int n;
    ter_mosaic_report *rep;
} placing;

/* Cell `idx`'s window into the mosaic: the first by name keeps what is
 * covered already (so the result does not depend on anything but names). */
static void place(placing *p, int idx, const float *buf, int col0, int row0, int w, int h)
{
    for (int r = 0; r < h; r++) {
        const int mr = row0 + r;
        if (mr < 0 || mr >= p->R)
            continue;
        for (int c = 0; c < w; c++) {
            const int mc = col0 + c;
            const float v = buf[(long)r * w + c];
            if (mc < 0 || mc >= p->C || !isfinite(v))
                continue;
            const long k = (long)mr * p->C + mc;
            if (p->owner[k]) {
                const int o = p->owner[k] - 1;
                p->rep->overlap_posts++;
                const double d = fabs((double)p->z[k] - (double)v);
                if (d > p->rep->overlap_max_diff)
                    p->rep->overlap_max_diff = d;
                p->pair[(long)o * p->n + idx] = 1;
                continue;
            }
            p->z[k] = v;
            p->owner[k] = (int16_t)(idx + 1);
        }
    }
}

typedef ter__mosaic_job mosaic_job;

/* Opens every cell, picks the reference (the first readable by name) and
 * each cell's extent in its CRS. */
ter_status ter__mosaic_open_all(mosaic_job *j, int *ref)
{
    *ref = -1;
    for (int i = 0; i < j->n; i++) {
        ter_mosaic_cell *c = &j->rep->cells[i];
        snprintf(c->file, sizeof c->file, "%s", j->names[i]);
        if (open_cell(j->dir, c, &j->srcs[i]) != 0) {
            j->rep->failed_count++;
            continue;
        }
        if (*ref < 0)
            *ref = i;
    }
    if (*ref < 0)
        return ter__err(j->err, TER_ERR_FORMAT, "tiles:%s: no cell could be read (%s: %s)",
                        j->dir, j->rep->cells[0].file, j->rep->cells[0].error);
    const src *r = &j->srcs[*ref];
    crs_label(r->srs, j->rep->crs, sizeof j->rep->crs);
    for (int i = 0; i < j->n; i++) {
        src *sc = &j->srcs[i];
        ter_mosaic_cell *c = &j->rep->cells[i];
        if (!sc->ds || c->failed)
            continue;
        if (same_crs(sc->srs, r->srs)) {
            extent_native(sc->gt, c->cols, c->rows, &sc->w, &sc->s, &sc->e, &sc->n);
            /* On the reference's lattice: the same pixel size, edges a whole
             * number of pixels apart (either row or column order). */
            long dc, dr;
            sc->direct = fabs(fabs(sc->gt[1]) - fabs(r->gt[1])) <= 1e-9 * fabs(r->gt[1]) &&
                         fabs(fabs(sc->gt[5]) - fabs(r->gt[5])) <= 1e-9 * fabs(r->gt[5]) &&
                         whole((sc->w - r->w) / fabs(r->gt[1]), &dc) &&
                         whole((sc->n - r->n) / fabs(r->gt[5]), &dr);
        } else {
            double ext[4];
            if (!sc->srs || !r->srs ||
                extent_in(sc->srs, r->srs, sc->gt, c->cols, c->rows, ext) != 0) {
                fail_cell(c, sc->srs && r->srs
                                 ? "cannot be transformed into the mosaic's CRS"
                                 : "has no CRS, and the mosaic's cells are not all in one CRS");
                j->rep->failed_count++;
                continue;
            }
            sc->w = ext[0], sc->s = ext[1], sc->e = ext[2], sc->n = ext[3];
            sc->direct = 0;
        }
        if (!sc->direct) {
            c->reprojected = true;
            j->rep->reprojected_count++;
        }
    }
    return TER_OK;
}

/* The mosaic's lattice: the reference's pixel size and origin, grown to the
 * union of the cells' extents. */
ter_status ter__mosaic_lattice(mosaic_job *j, int ref, double gt[6], int *C, int *R,
                               long max_posts)
{
    const src *r = &j->srcs[ref];
    double w = r->w, s = r->s, e = r->e, n = r->n;
    for (int i = 0; i < j->n; i++) {
        const src *sc = &j->srcs[i];
        if (!sc->ds || j->rep->cells[i].failed)
            continue;
        w = fmin(w, sc->w), s = fmin(s, sc->s), e = fmax(e, sc->e), n = fmax(n, sc->n);
    }
    const double px = fabs(r->gt[1]), py = fabs(r->gt[5]);
    /* Whole pixels from the reference's north-west corner. */
    const double rw = r->gt[1] > 0 ? r->gt[0] : r->gt[0] + j->rep->cells[ref].cols * r->gt[1];
    const double rn = r->gt[5] < 0 ? r->gt[3] : r->gt[3] + j->rep->cells[ref].rows * r->gt[5];
    const double c0 = floor((w - rw) / px + 1e-6), c1 = ceil((e - rw) / px - 1e-6);
    const double r0 = floor((rn - n) / py + 1e-6), r1 = ceil((rn - s) / py - 1e-6);
    const double cols = c1 - c0, rows = r1 - r0;
    if (!(cols >= 2 && rows >= 2) || cols * rows > (double)max_posts || cols > TER_MAX_SIDE ||
        rows > TER_MAX_SIDE)
        return ter__err(j->err, TER_ERR_CAPACITY,
                        "tiles:%s: the mosaic would be %.0f x %.0f posts, beyond the limit of "
                        "%ld posts and %d a side (or under 2 x 2)",
                        j->dir, cols, rows, max_posts, TER_MAX_SIDE);
    gt[0] = rw + c0 * px, gt[1] = px, gt[2] = 0;
    gt[3] = rn - r0 * py, gt[4] = 0, gt[5] = -py;
    *C = (int)cols, *R = (int)rows;
    return TER_OK;
}

static ter_status place_all(mosaic_job *j, GDALDatasetH mos, placing *p)
{
    double mgt[6];
    GDALGetGeoTransform(mos, mgt);
    for (int i = 0; i < j->n; i++) {
        src *sc = &j->srcs[i];
        ter_mosaic_cell *c = &j->rep->cells[i];
        if (!sc->ds || c->failed)
            continue;
        int col0, row0, w, h;
        ter__mosaic_footprint(sc, c, mgt, p->C, p->R, &col0, &row0, &w, &h);
        float *buf = w > 0 && h > 0 ? malloc((size_t)w * (size_t)h * sizeof *buf) : NULL;
        int rc = -1;
        if (buf && sc->direct) /* on the mosaic's lattice: post for post */
            rc = ter__mosaic_read_direct(sc, c, 0, 0, w, h, buf);
        else if (buf)
            rc = ter__mosaic_read_warped(sc, mgt, GDALGetSpatialRef(mos), col0, row0, w, h, 0, 0,
                                         w, h, buf);
        if (rc != 0) {
            fail_cell(c, buf ? CPLGetLastErrorMsg() : "out of memory");
            j->rep->failed_count++;
            free(buf);
            continue;
        }
        c->col0 = col0;
        c->row0 = p->R - (row0 + h); /* reported with row 0 south, as ter_grid */
        place(p, i, buf, col0, row0, w, h);
        free(buf);
    }
    return TER_OK;
}

static void count_pairs_and_gaps(placing *p)
{
    for (long k = 0; k < (long)p->n * p->n; k++)
        p->rep->overlap_pairs += p->pair[k];
    for (long k = 0; k < (long)p->C * p->R; k++)
        if (!p->owner[k])
            p->rep->gap_posts++;
}

static ter_status build(mosaic_job *j, ter_grid *g)
{
    int ref;
    ter_status s = ter__mosaic_open_all(j, &ref);
    if (s != TER_OK)
        return s;
    double gt[6];
    int C = 0, R = 0;
    if ((s = ter__mosaic_lattice(j, ref, gt, &C, &R, TER_MOSAIC_MAX_POSTS)) != TER_OK)
        return s;
    GDALDatasetH mos = GDALCreate(GDALGetDriverByName("MEM"), "", C, R, 1, GDT_Float32, NULL);
    if (!mos)
        return ter__err(j->err, TER_ERR_NOMEM, "tiles:%s: cannot allocate %d x %d posts", j->dir,
                        C, R);
    GDALSetGeoTransform(mos, gt);
    if (j->srcs[ref].srs)
        GDALSetSpatialRef(mos, j->srcs[ref].srs);
    placing p = {C, R, NULL, NULL, NULL, j->n, j->rep};
    p.z = malloc((size_t)C * (size_t)R * sizeof *p.z);
    p.owner = calloc((size_t)C * (size_t)R, sizeof *p.owner);
    p.pair = calloc((size_t)j->n * (size_t)j->n, 1);
    if (!p.z || !p.owner || !p.pair) {
        s = ter__err(j->err, TER_ERR_NOMEM, "tiles:%s: cannot allocate %d x %d posts", j->dir, C,
                     R);
        goto out;
    }
    for (long k = 0; k < (long)C * R; k++)
        p.z[k] = NAN;
    if ((s = place_all(j, mos, &p)) != TER_OK)
        goto out;
    count_pairs_and_gaps(&p);
    if (GDALRasterIO(GDALGetRasterBand(mos, 1), GF_Write, 0, 0, C, R, p.z, C, R, GDT_Float32, 0,
                     0) != CE_None) {
        s = ter__err(j->err, TER_ERR_NOMEM, "tiles:%s: cannot write the mosaic", j->dir);
        goto out;
    }
    char label[300];
    snprintf(label, sizeof label, "tiles:%s", j->dir);
    s = ter__grid_from_gdal(mos, label, g, j->err);
    if (s == TER_OK)
        snprintf(g->report.format, sizeof g->report.format, "mosaic");
out:
    free(p.z);
    free(p.owner);
    free(p.pair);
    GDALClose(mos);
    return s;
}

ter_status ter_mosaic_load(ter_grid *g, const char *dir, ter_mosaic_report *rep_out,
                           ter_error *err)
{
    memset(g, 0, sizeof *g);
    ter_mosaic_report local, *rep = rep_out ? rep_out : &local;
    memset(rep, 0, sizeof *rep);
    char **names = NULL;
    int n = 0;
    ter_status s = ter__mosaic_list(dir, &names, &n, &rep->skipped_files, err);
    if (s != TER_OK)
        return s;
    rep->cells = calloc((size_t)n, sizeof *rep->cells);
    src *srcs = calloc((size_t)n, sizeof *srcs);
    if (!rep->cells || !srcs) {
        s = ter__err(err, TER_ERR_NOMEM, "tiles:%s: out of memory", dir);
    } else {
        rep->cell_count = n;
        GDALAllRegister();
        CPLPushErrorHandler(CPLQuietErrorHandler);
        mosaic_job j = {dir, names, n, srcs, rep, err};
        s = build(&j, g);
        CPLPopErrorHandler();
    }
    ter__mosaic_close_all(names, srcs, n);
    if (s != TER_OK || !rep_out)
        ter_mosaic_report_free(rep);
    return s;
}

#endif
