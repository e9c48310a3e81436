/* SPDX-License-Identifier: MIT
 * ter_load.c: grid file loaders (auvsim text grid, ESRI ASCII, raw float32,
 * GDAL when built in) and the world names. */
#include "ter.h"
#include "ter_internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#ifdef AUVSIM_HAVE_GDAL
/* GDAL's C headers are not -Wpedantic clean (enumerators above INT_MAX). */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#pragma GCC diagnostic pop
#endif

ter_status ter__err(ter_error *err, ter_status s, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->status = s;
    }
    return s;
}

double ter__m_per_deg_lat(double lat)
{
    double p = lat * TER_PI / 180.0;
    return 111132.92 - 559.82 * cos(2 * p) + 1.175 * cos(4 * p) - 0.0023 * cos(6 * p);
}

double ter__m_per_deg_lon(double lat)
{
    double p = lat * TER_PI / 180.0;
    return 111412.84 * cos(p) - 93.5 * cos(3 * p) + 0.118 * cos(5 * p);
}

bool ter_have_gdal(void)
{
#ifdef AUVSIM_HAVE_GDAL
    return true;
#else
    return false;
#endif
}

/* Flip rows so row 0 is the south row. */
/* Length of the token at p (up to whitespace), at most 20, for messages. */
static int token_len(const char *p)
{
    int n = 0;
    while (n < 20 && p[n] && !isspace((unsigned char)p[n]))
        n++;
    return n;
}

static void flip_rows(ter_grid *g)
{
    const int C = g->cols;
    for (int a = 0, b = g->rows - 1; a < b; a++, b--) {
        float *ra = g->elev + (long)a * C, *rb = g->elev + (long)b * C;
        for (int c = 0; c < C; c++) {
            float t = ra[c];
            ra[c] = rb[c];
            rb[c] = t;
        }
    }
}

/* Spacing in metres from a geographic or projected georeference. */
static void spacing_from_geo(ter_grid *g)
{
    ter_georef *q = &g->geo;
    if (q->crs == TER_CRS_GEOGRAPHIC) {
        double lat = q->north0 + 0.5 * (g->rows - 1) * q->step_n;
        g->dx = q->step_e * ter__m_per_deg_lon(lat);
        g->dy = q->step_n * ter__m_per_deg_lat(lat);
    }
}

/* ------------------------------------------------------------- text grid */

typedef struct lexer {
    FILE *f;
    const char *path;
    int line;
    char buf[1 << 16];
} lexer;

/* Next non-empty, non-comment line into l->buf (comment stripped); 0 at EOF. */
static int next_line(lexer *l)
{
    while (fgets(l->buf, sizeof l->buf, l->f)) {
        l->line++;
        char *h = strchr(l->buf, '#');
        if (h)
            *h = '\0';
        char *p = l->buf;
        while (isspace((unsigned char)*p))
            p++;
        if (*p)
            return 1;
    }
    return 0;
}

typedef struct text_header {
    int cols, rows;
    double dx, dy;
    int north_first; /* default 1 */
    int depth_positive;
    int has_nodata;
    double nodata;
    ter_georef geo;
} text_header;

/* Parse "key value..." header lines until `data` (or EOF for sidecars).
 * Returns TER_OK, filling h. */
static ter_status parse_header(lexer *l, text_header *h, int need_data, ter_error *err)
{
    memset(h, 0, sizeof *h);
    h->north_first = 1;
    for (;;) {
        if (!next_line(l)) {
            if (need_data)
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: missing 'data' line", l->path,
                                l->line);
            break;
        }
        char key[32] = "", a[96] = "";
        double v[4];
        if (sscanf(l->buf, " %31s", key) != 1)
            continue;
        if (strcmp(key, "data") == 0)
            break;
        const char *rest = strstr(l->buf, key) + strlen(key);
        if (!strcmp(key, "cols") || !strcmp(key, "rows")) {
            long n;
            char *end;
            errno = 0;
            n = strtol(rest, &end, 10);
            if (end == rest || n < 2 || n > 200000 || errno)
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: %s must be an integer >= 2",
                                l->path, l->line, key);
            if (key[0] == 'c')
                h->cols = (int)n;
            else
                h->rows = (int)n;
        } else if (!strcmp(key, "dx") || !strcmp(key, "dy")) {
            if (sscanf(rest, "%lf", &v[0]) != 1 || !(v[0] > 0) || !isfinite(v[0]))
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: %s must be a positive number",
                                l->path, l->line, key);
            if (key[1] == 'x')
                h->dx = v[0];
            else
                h->dy = v[0];
        } else if (!strcmp(key, "first_row")) {
            if (sscanf(rest, "%95s", a) != 1 || (strcmp(a, "north") && strcmp(a, "south")))
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: first_row must be north or south",
                                l->path, l->line);
            h->north_first = a[0] == 'n';
        } else if (!strcmp(key, "values")) {
            if (sscanf(rest, "%95s", a) != 1 || (strcmp(a, "elevation") && strcmp(a, "depth")))
                return ter__err(err, TER_ERR_FORMAT,
                                "%s:%d: values must be elevation or depth", l->path, l->line);
            h->depth_positive = a[0] == 'd';
        } else if (!strcmp(key, "nodata")) {
            if (sscanf(rest, "%lf", &h->nodata) != 1)
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: nodata needs a number", l->path,
                                l->line);
            h->has_nodata = 1;
        } else if (!strcmp(key, "geographic") || !strcmp(key, "projected")) {
            if (sscanf(rest, "%lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3]) != 4 ||
                !(v[2] > 0) || !(v[3] > 0))
                return ter__err(err, TER_ERR_FORMAT,
                                "%s:%d: %s needs EAST0 NORTH0 STEP_E STEP_N (steps > 0)",
                                l->path, l->line, key);
            h->geo.crs = key[0] == 'g' ? TER_CRS_GEOGRAPHIC : TER_CRS_PROJECTED;
            h->geo.east0 = v[0];
            h->geo.north0 = v[1];
            h->geo.step_e = v[2];
            h->geo.step_n = v[3];
            snprintf(h->geo.name, sizeof h->geo.name, "%s",
                     key[0] == 'g' ? "geographic lon/lat" : "projected");
        } else if (!strcmp(key, "auvsim-grid")) {
            /* magic repeated: ignore */
        } else {
            return ter__err(err, TER_ERR_FORMAT, "%s:%d: unknown key '%s'", l->path, l->line,
                            key);
        }
    }
    if (h->cols == 0 || h->rows == 0)
        return ter__err(err, TER_ERR_FORMAT, "%s:%d: cols and rows are required", l->path,
                        l->line);
    if (h->geo.crs == TER_CRS_PROJECTED) {
        if (h->dx == 0)
            h->dx = h->geo.step_e;
        if (h->dy == 0)
            h->dy = h->geo.step_n;
    }
    if (h->geo.crs != TER_CRS_GEOGRAPHIC && (h->dx == 0 || h->dy == 0))
        return ter__err(err, TER_ERR_FORMAT, "%s:%d: dx and dy are required", l->path, l->line);
    return TER_OK;
}

static ter_status grid_from_header(ter_grid *g, const text_header *h)
{
    ter_status s = ter_grid_create(g, h->cols, h->rows, h->dx > 0 ? h->dx : 1,
                                   h->dy > 0 ? h->dy : 1);
    if (s != TER_OK)
        return s;
    if (h->geo.crs != TER_CRS_NONE) {
        g->geo = h->geo;
        if (h->north_first) /* the header gives the first post of the file: make it SW */
            g->geo.north0 = h->geo.north0 - (h->rows - 1) * h->geo.step_n;
    }
    if (h->geo.crs == TER_CRS_GEOGRAPHIC && (h->dx == 0 || h->dy == 0))
        spacing_from_geo(g);
    g->x0 = -0.5 * (g->rows - 1) * g->dy;
    g->y0 = -0.5 * (g->cols - 1) * g->dx;
    g->report.has_nodata = h->has_nodata;
    g->report.nodata = h->nodata;
    return TER_OK;
}

/* Store one file value (elevation or depth; NoData becomes NAN). */
static inline float file_value(const text_header *h, double v)
{
    if (!isfinite(v) || (h->has_nodata && v == h->nodata))
        return NAN;
    return (float)(h->depth_positive ? -v : v);
}

ter_status ter_load_text(ter_grid *g, const char *path, ter_error *err)
{
    memset(g, 0, sizeof *g);
    lexer *l = calloc(1, sizeof *l);
    if (!l)
        return ter__err(err, TER_ERR_NOMEM, "%s: out of memory", path);
    l->path = path;
    l->f = fopen(path, "r");
    if (!l->f) {
        ter_status s = ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
        free(l);
        return s;
    }
    ter_status s = TER_OK;
    if (!next_line(l) || strncmp(l->buf, "auvsim-grid", 11) != 0) {
        s = ter__err(err, TER_ERR_FORMAT, "%s:%d: not an auvsim grid (first line must be "
                     "'auvsim-grid 1')", path, l->line ? l->line : 1);
        goto done;
    }
    if (atoi(l->buf + 11) != 1) {
        s = ter__err(err, TER_ERR_FORMAT, "%s:%d: unsupported auvsim-grid version", path,
                     l->line);
        goto done;
    }
    text_header h;
    if ((s = parse_header(l, &h, 1, err)) != TER_OK)
        goto done;
    if ((s = grid_from_header(g, &h)) != TER_OK) {
        ter__err(err, s, "%s: cannot allocate %d x %d grid", path, h.cols, h.rows);
        goto done;
    }
    for (int i = 0; i < h.rows; i++) {
        if (!next_line(l)) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: truncated: expected %d data rows, found %d",
                         path, l->line, h.rows, i);
            goto done;
        }
        int r = h.north_first ? h.rows - 1 - i : i;
        char *p = l->buf;
        for (int c = 0; c < h.cols; c++) {
            char *end;
            double v = strtod(p, &end);
            if (end == p) {
                while (isspace((unsigned char)*p))
                    p++;
                if (*p == '\0')
                    s = ter__err(err, TER_ERR_FORMAT,
                                 "%s:%d: expected %d values, found %d", path, l->line, h.cols, c);
                else
                    s = ter__err(err, TER_ERR_FORMAT, "%s:%d: bad number '%.*s'", path,
                                 l->line, token_len(p), p);
                goto done;
            }
            p = end;
            g->elev[(long)r * h.cols + c] = file_value(&h, v);
        }
        while (isspace((unsigned char)*p))
            p++;
        if (*p) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: more than %d values", path, l->line,
                         h.cols);
            goto done;
        }
    }
    if (next_line(l)) {
        s = ter__err(err, TER_ERR_FORMAT, "%s:%d: data after the last row", path, l->line);
        goto done;
    }
    snprintf(g->report.format, sizeof g->report.format, "text");
    g->report.flipped = h.north_first;
    ter_grid_finish(g, true);
done:
    fclose(l->f);
    free(l);
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}

ter_status ter_save_text(const ter_grid *g, const char *path, ter_error *err)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
    fprintf(f, "auvsim-grid 1\ncols %d\nrows %d\ndx %.17g\ndy %.17g\nfirst_row south\n"
               "values elevation\n", g->cols, g->rows, g->dx, g->dy);
    if (g->geo.crs != TER_CRS_NONE)
        fprintf(f, "%s %.17g %.17g %.17g %.17g\n",
                g->geo.crs == TER_CRS_GEOGRAPHIC ? "geographic" : "projected", g->geo.east0,
                g->geo.north0, g->geo.step_e, g->geo.step_n);
    fprintf(f, "data\n");
    for (int r = 0; r < g->rows; r++) {
        for (int c = 0; c < g->cols; c++)
            fprintf(f, c ? " %.9g" : "%.9g", g->elev[(long)r * g->cols + c]);
        fputc('\n', f);
    }
    if (fclose(f) != 0)
        return ter__err(err, TER_ERR_IO, "%s: write failed", path);
    return TER_OK;
}

/* ------------------------------------------------------------ ESRI ASCII */

ter_status ter_load_esri_ascii(ter_grid *g, const char *path, ter_error *err)
{
    memset(g, 0, sizeof *g);
    lexer *l = calloc(1, sizeof *l);
    if (!l)
        return ter__err(err, TER_ERR_NOMEM, "%s: out of memory", path);
    l->path = path;
    l->f = fopen(path, "r");
    if (!l->f) {
        ter_status s = ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
        free(l);
        return s;
    }
    ter_status s = TER_OK;
    long ncols = 0, nrows = 0;
    double xll = NAN, yll = NAN, cs = 0, dxs = 0, dys = 0, nodata = 0;
    int center = 0, has_nd = 0, nkeys = 0;
    long pos = 0;
    for (;;) {
        pos = ftell(l->f);
        int saved_line = l->line;
        if (!next_line(l)) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: truncated header", path, l->line);
            goto done;
        }
        char key[32];
        double v;
        if (sscanf(l->buf, " %31s %lf", key, &v) != 2 || isdigit((unsigned char)key[0]) ||
            key[0] == '-' || key[0] == '.') {
            fseek(l->f, pos, SEEK_SET);
            l->line = saved_line;
            break;
        }
        for (char *k = key; *k; k++)
            *k = (char)tolower((unsigned char)*k);
        nkeys++;
        if (!strcmp(key, "ncols"))
            ncols = (long)v;
        else if (!strcmp(key, "nrows"))
            nrows = (long)v;
        else if (!strcmp(key, "xllcorner"))
            xll = v;
        else if (!strcmp(key, "yllcorner"))
            yll = v;
        else if (!strcmp(key, "xllcenter")) {
            xll = v;
            center = 1;
        } else if (!strcmp(key, "yllcenter")) {
            yll = v;
            center = 1;
        } else if (!strcmp(key, "cellsize"))
            cs = v;
        else if (!strcmp(key, "dx"))
            dxs = v;
        else if (!strcmp(key, "dy"))
            dys = v;
        else if (!strcmp(key, "nodata_value")) {
            nodata = v;
            has_nd = 1;
        } else {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: unknown ESRI ASCII key '%s'", path,
                         l->line, key);
            goto done;
        }
    }
    if (dxs == 0)
        dxs = cs;
    if (dys == 0)
        dys = cs;
    if (ncols < 2 || nrows < 2 || !(dxs > 0) || !(dys > 0) || !isfinite(xll) || !isfinite(yll)) {
        s = ter__err(err, TER_ERR_FORMAT,
                     "%s:%d: header needs ncols, nrows >= 2, xll/yll and a positive cellsize",
                     path, l->line);
        goto done;
    }
    text_header h;
    memset(&h, 0, sizeof h);
    h.cols = (int)ncols;
    h.rows = (int)nrows;
    h.north_first = 1;
    h.has_nodata = has_nd;
    h.nodata = nodata;
    /* Geographic when the .prj says so, or when the numbers can only be degrees. */
    int geographic = 0;
    {
        char prj[1024];
        snprintf(prj, sizeof prj, "%s", path);
        char *dot = strrchr(prj, '.');
        if (dot && strlen(dot) >= 4)
            strcpy(dot, ".prj");
        FILE *pf = fopen(prj, "r");
        if (pf) {
            char t[512] = "";
            size_t n = fread(t, 1, sizeof t - 1, pf);
            t[n] = '\0';
            fclose(pf);
            geographic = strstr(t, "GEOGCS") && !strstr(t, "PROJCS");
            if (!geographic && !strstr(t, "PROJCS") && strstr(t, "Projection") &&
                strstr(t, "GEOGRAPHIC"))
                geographic = 1;
        } else {
            geographic = fabs(xll) <= 360 && fabs(yll) <= 90 && dxs < 1 && dys < 1;
        }
    }
    double e0 = center ? xll : xll + 0.5 * dxs, n0 = center ? yll : yll + 0.5 * dys;
    h.geo.crs = geographic ? TER_CRS_GEOGRAPHIC : TER_CRS_PROJECTED;
    h.geo.east0 = e0;
    h.geo.north0 = n0 + (nrows - 1) * dys; /* the first post of the file is the NW one */
    h.geo.step_e = dxs;
    h.geo.step_n = dys;
    snprintf(h.geo.name, sizeof h.geo.name, "%s", geographic ? "geographic lon/lat" : "projected");
    if (!geographic) {
        h.dx = dxs;
        h.dy = dys;
    }
    if ((s = grid_from_header(g, &h)) != TER_OK) {
        ter__err(err, s, "%s: cannot allocate %ld x %ld grid", path, ncols, nrows);
        goto done;
    }
    /* Values: free-form whitespace-separated, rows north first. */
    long total = ncols * nrows, k = 0;
    while (k < total && next_line(l)) {
        char *p = l->buf;
        for (;;) {
            char *end;
            double v = strtod(p, &end);
            if (end == p) {
                while (isspace((unsigned char)*p))
                    p++;
                if (*p) {
                    s = ter__err(err, TER_ERR_FORMAT, "%s:%d: bad number '%.*s'", path,
                                 l->line, token_len(p), p);
                    goto done;
                }
                break;
            }
            p = end;
            if (k >= total) {
                s = ter__err(err, TER_ERR_FORMAT, "%s:%d: more than %ld values", path, l->line,
                             total);
                goto done;
            }
            long i = k / ncols, c = k % ncols;
            g->elev[(nrows - 1 - i) * ncols + c] = file_value(&h, v);
            k++;
        }
    }
    if (k < total) {
        s = ter__err(err, TER_ERR_FORMAT, "%s:%d: truncated: expected %ld values, found %ld",
                     path, l->line, total, k);
        goto done;
    }
    snprintf(g->report.format, sizeof g->report.format, "esri-ascii");
    g->report.flipped = true;
    ter_grid_finish(g, true);
done:
    fclose(l->f);
    free(l);
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}

/* ------------------------------------------------------------- raw float */

ter_status ter_load_raw(ter_grid *g, const char *path, const ter_raw_desc *d, ter_error *err)
{
    memset(g, 0, sizeof *g);
    if (d->cols < 2 || d->rows < 2 || !(d->dx > 0) || !(d->dy > 0))
        return ter__err(err, TER_ERR_ARG, "%s: raw grid needs cols, rows >= 2 and dx, dy > 0",
                        path);
    FILE *f = fopen(path, "rb");
    if (!f)
        return ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    long want = (long)d->cols * d->rows * 4;
    if (size != want) {
        fclose(f);
        return ter__err(err, TER_ERR_FORMAT, "%s: size %ld bytes, expected %ld (%d x %d float32)%s",
                        path, size, want, d->cols, d->rows, size < want ? ": truncated" : "");
    }
    ter_status s = ter_grid_create(g, d->cols, d->rows, d->dx, d->dy);
    if (s != TER_OK) {
        fclose(f);
        return ter__err(err, s, "%s: cannot allocate", path);
    }
    text_header h;
    memset(&h, 0, sizeof h);
    h.depth_positive = d->depth_positive;
    h.has_nodata = d->has_nodata;
    h.nodata = d->nodata;
    for (int i = 0; i < d->rows; i++) {
        int r = d->north_first ? d->rows - 1 - i : i;
        float *row = g->elev + (long)r * d->cols;
        if (fread(row, 4, (size_t)d->cols, f) != (size_t)d->cols) {
            fclose(f);
            ter_grid_free(g);
            return ter__err(err, TER_ERR_IO, "%s: read failed", path);
        }
        for (int c = 0; c < d->cols; c++) {
            uint8_t b[4];
            memcpy(b, &row[c], 4); /* little-endian on disk */
            uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                         (uint32_t)b[3] << 24;
            float v;
            memcpy(&v, &u, 4);
            row[c] = file_value(&h, v);
        }
    }
    fclose(f);
    snprintf(g->report.format, sizeof g->report.format, "raw-f32");
    g->report.flipped = d->north_first;
    g->report.has_nodata = d->has_nodata;
    g->report.nodata = d->nodata;
    ter_grid_finish(g, true);
    return TER_OK;
}

/* FILE.hdr beside a raw file, in text-grid header syntax (no data). */
static ter_status load_raw_sidecar(ter_grid *g, const char *path, ter_error *err)
{
    char hdr[1100];
    snprintf(hdr, sizeof hdr, "%s.hdr", path);
    lexer *l = calloc(1, sizeof *l);
    if (!l)
        return ter__err(err, TER_ERR_NOMEM, "%s: out of memory", path);
    l->path = hdr;
    l->f = fopen(hdr, "r");
    if (!l->f) {
        free(l);
        return ter__err(err, TER_ERR_FORMAT,
                        "%s: raw float32 needs a sidecar %s (cols, rows, dx, dy ...)", path, hdr);
    }
    text_header h;
    ter_status s = parse_header(l, &h, 0, err);
    fclose(l->f);
    free(l);
    if (s != TER_OK)
        return s;
    ter_raw_desc d = {h.cols, h.rows, h.dx, h.dy, h.north_first != 0, h.depth_positive != 0,
                      h.has_nodata != 0, h.nodata};
    if (h.geo.crs == TER_CRS_GEOGRAPHIC && (d.dx == 0 || d.dy == 0)) {
        double lat = h.geo.north0;
        d.dx = h.geo.step_e * ter__m_per_deg_lon(lat);
        d.dy = h.geo.step_n * ter__m_per_deg_lat(lat);
    }
    s = ter_load_raw(g, path, &d, err);
    if (s == TER_OK && h.geo.crs != TER_CRS_NONE) {
        g->geo = h.geo;
        if (h.north_first)
            g->geo.north0 -= (h.rows - 1) * h.geo.step_n;
    }
    return s;
}

/* ------------------------------------------------------------------ GDAL */

#ifdef AUVSIM_HAVE_GDAL
/* A grid from an open GDAL dataset (a file, or the mosaic's in-memory one):
 * the georeference, the spacing in metres, hygiene and normals. `path`
 * names it in messages. Leaves ds open; the caller has pushed an error
 * handler. */
ter_status ter__grid_from_gdal(void *dataset, const char *path, ter_grid *g, ter_error *err)
{
    GDALDatasetH ds = dataset;
    memset(g, 0, sizeof *g);
    ter_status s = TER_OK;
    int C = GDALGetRasterXSize(ds), R = GDALGetRasterYSize(ds);
    double gt[6];
    if (GDALGetRasterCount(ds) < 1 || C < 2 || R < 2) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: no raster band of at least 2 x 2", path);
        goto out;
    }
    if (GDALGetGeoTransform(ds, gt) != CE_None) {
        gt[0] = 0; gt[1] = 1; gt[2] = 0; gt[3] = 0; gt[4] = 0; gt[5] = -1;
    }
    if (gt[2] != 0 || gt[4] != 0) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: rotated rasters are not supported", path);
        goto out;
    }
    GDALRasterBandH band = GDALGetRasterBand(ds, 1);
    int has_nd = 0;
    double nd = GDALGetRasterNoDataValue(band, &has_nd);
    if ((s = ter_grid_create(g, C, R, 1, 1)) != TER_OK) {
        ter__err(err, s, "%s: cannot allocate %d x %d", path, C, R);
        goto out;
    }
    if (GDALRasterIO(band, GF_Read, 0, 0, C, R, g->elev, C, R, GDT_Float32, 0, 0) != CE_None) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: read failed: %s", path, CPLGetLastErrorMsg());
        goto out;
    }
    {
        const char *drv = GDALGetDriverShortName(GDALGetDatasetDriver(ds));
        snprintf(g->report.format, sizeof g->report.format, "%s", drv ? drv : "gdal");
    }
    for (long i = 0; i < (long)C * R; i++) {
        float v = g->elev[i];
        if (!isfinite(v) || (has_nd && (double)v == (double)(float)nd) ||
            (!strcmp(g->report.format, "DTED") && v <= -32767.0f))
            g->elev[i] = NAN;
    }
    g->report.has_nodata = has_nd != 0;
    g->report.nodata = nd;
    /* GDAL row 0 is at gt[3]; with gt[5] < 0 that is the north row: flip to
     * make row 0 south. gt[5] > 0 is a south-up raster: already south first. */
    double step_e = fabs(gt[1]), step_n = fabs(gt[5]);
    double west_edge = gt[1] > 0 ? gt[0] : gt[0] + C * gt[1];
    if (gt[1] < 0) { /* east-to-west columns: mirror them */
        for (int r = 0; r < R; r++) {
            float *row = g->elev + (long)r * C;
            for (int a = 0, b = C - 1; a < b; a++, b--) {
                float t = row[a];
                row[a] = row[b];
                row[b] = t;
            }
        }
    }
    double south_edge;
    if (gt[5] < 0) {
        flip_rows(g);
        g->report.flipped = true;
        south_edge = gt[3] + R * gt[5];
    } else {
        south_edge = gt[3];
        g->report.flipped = false;
    }
    g->geo.step_e = step_e;
    g->geo.step_n = step_n;
    g->geo.east0 = west_edge + 0.5 * step_e; /* pixel-is-area: post at the cell centre */
    g->geo.north0 = south_edge + 0.5 * step_n;
    g->geo.crs = TER_CRS_PROJECTED;
    snprintf(g->geo.name, sizeof g->geo.name, "unknown");
    double lin = 1.0;
    int mercator = 0;
    OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
    if (srs) {
        const char *nm = OSRGetName(srs);
        const char *auth = OSRGetAuthorityName(srs, NULL);
        const char *code = OSRGetAuthorityCode(srs, NULL);
        if (auth && code)
            snprintf(g->geo.name, sizeof g->geo.name, "%s:%s %s", auth, code, nm ? nm : "");
        else
            snprintf(g->geo.name, sizeof g->geo.name, "%s", nm ? nm : "unnamed");
        if (OSRIsGeographic(srs))
            g->geo.crs = TER_CRS_GEOGRAPHIC;
        else
            lin = OSRGetLinearUnits(srs, NULL);
        const char *proj = OSRGetAttrValue(srs, "PROJECTION", 0);
        mercator = (proj && strstr(proj, "Mercator")) || (code && !strcmp(code, "3857"));
    } else if (fabs(gt[0]) <= 360 && fabs(gt[3]) <= 90 && step_e < 1) {
        g->geo.crs = TER_CRS_GEOGRAPHIC;
        snprintf(g->geo.name, sizeof g->geo.name, "assumed geographic");
    }
    if (g->geo.crs == TER_CRS_GEOGRAPHIC) {
        spacing_from_geo(g);
    } else {
        g->dx = step_e * lin;
        g->dy = step_n * lin;
        if (mercator) { /* true ground distance: scale by cos(latitude) */
            double ny = (g->geo.north0 + 0.5 * (R - 1) * step_n) * lin;
            double lat = 2 * atan(exp(ny / 6378137.0)) - TER_PI / 2;
            g->dx *= cos(lat);
            g->dy *= cos(lat);
        }
    }
    if (!(g->dx > 0) || !(g->dy > 0)) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: bad pixel size", path);
        goto out;
    }
    g->x0 = -0.5 * (R - 1) * g->dy;
    g->y0 = -0.5 * (C - 1) * g->dx;
    ter_grid_finish(g, true);
out:
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}
#endif

ter_status ter_load_gdal(ter_grid *g, const char *path, ter_error *err)
{
    memset(g, 0, sizeof *g);
#ifndef AUVSIM_HAVE_GDAL
    return ter__err(err, TER_ERR_UNSUPPORTED,
                    "%s: this format needs GDAL, and auvsim was built without it", path);
#else
    GDALAllRegister();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
    GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
    if (!ds) {
        const char *m = CPLGetLastErrorMsg();
        ter_status s = ter__err(err, TER_ERR_FORMAT, "%s: cannot read: %s", path,
                                m && *m ? m : "not a recognised raster");
        CPLPopErrorHandler();
        return s;
    }
    ter_status s = ter__grid_from_gdal(ds, path, g, err);
    GDALClose(ds);
    CPLPopErrorHandler();
    return s;
#endif
}

/* ------------------------------------------------------------- dispatch */

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    if (a < b)
        return 0;
    for (size_t i = 0; i < b; i++)
        if (tolower((unsigned char)s[a - b + i]) != tolower((unsigned char)suf[i]))
            return 0;
    return 1;
}

ter_status ter_load(ter_grid *g, const char *path, ter_error *err)
{
    memset(g, 0, sizeof *g);
    FILE *f = fopen(path, "rb");
    if (!f)
        return ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
    char magic[16] = "";
    size_t n = fread(magic, 1, sizeof magic - 1, f);
    magic[n] = '\0';
    fclose(f);
    if (strncmp(magic, "auvsim-grid", 11) == 0)
        return ter_load_text(g, path, err);
    if (ends_with(path, ".f32") || ends_with(path, ".raw"))
        return load_raw_sidecar(g, path, err);
#ifdef AUVSIM_HAVE_GDAL
    return ter_load_gdal(g, path, err);
#else
    if (ends_with(path, ".asc") || strncasecmp(magic, "ncols", 5) == 0)
        return ter_load_esri_ascii(g, path, err);
    return ter_load_gdal(g, path, err);
#endif
}

ter_status ter_world(ter_grid *g, const char *name, ter_error *err)
{
    if (!strcmp(name, "bay")) {
        ter_bay_desc d = ter_bay_default();
        ter_status s = ter_bay_generate(g, &d);
        if (s != TER_OK)
            return ter__err(err, s, "bay: cannot generate (out of memory?)");
        return s;
    }
    if (!strcmp(name, "flat")) {
        ter_status s = ter_grid_flat(g, 1025, 1025, 50, 50, 100);
        if (s != TER_OK)
            return ter__err(err, s, "flat: cannot allocate");
        return s;
    }
    if (!strncmp(name, "tiles:", 6))
        return ter_mosaic_load(g, name + 6, NULL, err);
    if (!strncmp(name, "terrain:", 8))
        name += 8;
    struct stat st;
    if (stat(name, &st) == 0 && S_ISDIR(st.st_mode)) /* a directory of cells */
        return ter_mosaic_load(g, name, NULL, err);
    return ter_load(g, name, err);
}
