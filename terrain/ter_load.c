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

#include "fio.h"

#ifdef AUVSIM_HAVE_GDAL
/* GDAL's C headers are not -Wpedantic clean (enumerators above INT_MAX). */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#pragma GCC diagnostic pop
#endif

/* The message is escaped: a path or a token from the file with control
 * bytes in it still prints as one line. */
ter_status ter__err(ter_error *err, ter_status s, const char *fmt, ...)
{
    if (err) {
        char raw[sizeof err->msg];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(raw, sizeof raw, fmt, ap);
        va_end(ap);
        fio_escape(err->msg, sizeof err->msg, raw);
        err->status = s;
    }
    return s;
}

/* Size of the file at path in bytes, -1 when it cannot be told. */
static long file_size(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return -1;
    return (long)st.st_size;
}

/* NULL when cols x rows is within the limits of ter.h, else why not. */
static const char *size_problem(long cols, long rows)
{
    if (cols < 2 || rows < 2)
        return "a grid needs at least 2 x 2 posts";
    if (cols > TER_MAX_SIDE || rows > TER_MAX_SIDE)
        return "more than 200000 posts a side (TER_MAX_SIDE)";
    if (cols * rows > TER_MAX_POSTS)
        return "more than 400040001 posts (TER_MAX_POSTS, 3.6 GB in memory)";
    return NULL;
}

/* NULL when metre spacings dx, dy are usable, else why not. */
static const char *spacing_problem(double dx, double dy)
{
    if (!isfinite(dx) || !isfinite(dy) || !(dx > 0) || !(dy > 0))
        return "the post spacing must be a finite number of metres > 0";
    if (dx < TER_MIN_SPACING || dy < TER_MIN_SPACING || dx > TER_MAX_SPACING ||
        dy > TER_MAX_SPACING)
        return "the post spacing must be from 1 mm to 1000 km (TER_MIN_SPACING, "
               "TER_MAX_SPACING)";
    return NULL;
}

/* NULL when a georeference of cols x rows posts (east0, north0 = the SW
 * post) is usable: every number finite, steps > 0, the far corner finite,
 * and for lon/lat every post within longitude +-360 and latitude +-90. */
static const char *georef_problem(const ter_georef *q, int cols, int rows)
{
    if (q->crs == TER_CRS_NONE)
        return NULL;
    if (!isfinite(q->east0) || !isfinite(q->north0))
        return "the origin must be finite numbers";
    if (!isfinite(q->step_e) || !isfinite(q->step_n) || !(q->step_e > 0) || !(q->step_n > 0))
        return "the steps must be finite numbers > 0";
    const double e1 = q->east0 + (cols - 1) * q->step_e, n1 = q->north0 + (rows - 1) * q->step_n;
    if (!isfinite(e1) || !isfinite(n1))
        return "the grid's far corner is not a finite coordinate";
    if (q->crs == TER_CRS_GEOGRAPHIC) {
        if (q->north0 < -90 || n1 > 90)
            return "latitudes must be within -90 to 90 degrees";
        if (q->east0 < -360 || e1 > 360)
            return "longitudes must be within -360 to 360 degrees";
    }
    return NULL;
}

/* Refuse a grid whose posts are mostly voids: the fill would invent the
 * terrain. Called by every loader before ter_grid_finish. */
static ter_status check_valid_posts(const ter_grid *g, const char *path, ter_error *err)
{
    const long n = (long)g->rows * g->cols;
    long valid = 0;
    for (long i = 0; i < n; i++) {
        const float z = g->elev[i];
        if (!isfinite(z))
            continue;
        if (fabsf(z) > TER_MAX_ELEVATION)
            return ter__err(err, TER_ERR_FORMAT,
                            "%s: the post at row %ld from the south, column %ld from the "
                            "west is %g m: beyond the %g m of any elevation "
                            "(TER_MAX_ELEVATION; an undeclared NoData value?)",
                            path, i / g->cols, i % g->cols, (double)z, TER_MAX_ELEVATION);
        valid++;
    }
    if (valid == 0 || valid < n / TER_MIN_VALID_DIVISOR)
        return ter__err(err, TER_ERR_FORMAT,
                        "%s: only %ld of %ld posts hold data (NoData, voids or not finite): at "
                        "least 1%% must, the void fill would invent the rest",
                        path, valid, n);
    return TER_OK;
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

/* Length of the token at p (up to whitespace), at most 20, for messages. */
static int token_len(const char *p)
{
    int n = 0;
    while (n < 20 && p[n] && !isspace((unsigned char)p[n]))
        n++;
    return n;
}

#ifdef AUVSIM_HAVE_GDAL /* the GDAL reader's helpers */
/* Flip rows so row 0 is the south row. */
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
#endif

/* ------------------------------------------------------------- text grid */

/* Lines of any length (getline), as long as the file's. */
typedef struct lexer {
    FILE *f;
    const char *path;
    int line;
    char *buf;
    size_t cap;
} lexer;

static void lexer_close(lexer *l)
{
    if (l->f)
        fclose(l->f);
    free(l->buf);
    free(l);
}

/* Next non-empty, non-comment line into l->buf (comment stripped); 0 at EOF. */
static int next_line(lexer *l)
{
    while (getline(&l->buf, &l->cap, l->f) >= 0) {
        if (l->line < 2147483647)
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
    ter_georef geo;   /* east0, north0: the file's first post (NW when north_first) */
    int geo_line;     /* where the georeference was given */
} text_header;

/* The header's georeference with the origin at the SW post. */
static ter_georef header_geo_sw(const text_header *h)
{
    ter_georef q = h->geo;
    if (q.crs != TER_CRS_NONE && h->north_first)
        q.north0 = h->geo.north0 - (h->rows - 1) * h->geo.step_n;
    return q;
}

/* Spacing in metres of a lon/lat header without dx/dy: at the grid's
 * centre latitude. */
static void header_spacing(text_header *h)
{
    if (h->geo.crs == TER_CRS_GEOGRAPHIC && (h->dx == 0 || h->dy == 0)) {
        ter_georef q = header_geo_sw(h);
        double lat = q.north0 + 0.5 * (h->rows - 1) * q.step_n;
        h->dx = q.step_e * ter__m_per_deg_lon(lat);
        h->dy = q.step_n * ter__m_per_deg_lat(lat);
    }
}

/* The checks every header gets before a grid is allocated: size limits,
 * georeference, spacing. `line`: the line named for size and spacing. */
static ter_status check_header(const char *path, int line, text_header *h, ter_error *err)
{
    const char *why = size_problem(h->cols, h->rows);
    if (why)
        return ter__err(err, TER_ERR_FORMAT, "%s:%d: %d x %d posts: %s", path, line, h->cols,
                        h->rows, why);
    ter_georef q = header_geo_sw(h);
    if ((why = georef_problem(&q, h->cols, h->rows)) != NULL)
        return ter__err(err, TER_ERR_FORMAT, "%s:%d: georeference: %s", path,
                        h->geo_line ? h->geo_line : line, why);
    header_spacing(h);
    if ((why = spacing_problem(h->dx, h->dy)) != NULL)
        return ter__err(err, TER_ERR_FORMAT, "%s:%d: dx %g m, dy %g m: %s", path,
                        h->geo_line ? h->geo_line : line, h->dx, h->dy, why);
    return TER_OK;
}

/* A text file holds at least 2 bytes a value (a digit and a separator):
 * refuse a header that declares more posts than the file can hold before
 * allocating them. */
static ter_status check_text_size(const char *path, int line, const text_header *h,
                                  ter_error *err)
{
    long size = file_size(path);
    long posts = (long)h->cols * h->rows;
    if (size >= 0 && posts > size / 2 + 1)
        return ter__err(err, TER_ERR_FORMAT,
                        "%s:%d: %d x %d posts cannot be in a file of %ld bytes (at least 2 "
                        "bytes a value): truncated or a wrong header",
                        path, line, h->cols, h->rows, size);
    return TER_OK;
}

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
            if (end == rest || n < 2 || n > TER_MAX_SIDE || errno)
                return ter__err(err, TER_ERR_FORMAT,
                                "%s:%d: %s must be a whole number from 2 to 200000 "
                                "(TER_MAX_SIDE)", l->path, l->line, key);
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
            if (sscanf(rest, "%lf", &h->nodata) != 1 || !isfinite(h->nodata))
                return ter__err(err, TER_ERR_FORMAT, "%s:%d: nodata needs a finite number",
                                l->path, l->line);
            h->has_nodata = 1;
        } else if (!strcmp(key, "geographic") || !strcmp(key, "projected")) {
            if (sscanf(rest, "%lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3]) != 4 ||
                !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || !isfinite(v[3]) ||
                !(v[2] > 0) || !(v[3] > 0))
                return ter__err(err, TER_ERR_FORMAT,
                                "%s:%d: %s needs EAST0 NORTH0 STEP_E STEP_N, finite numbers "
                                "(steps > 0)", l->path, l->line, key);
            if (key[0] == 'g' && (v[1] < -90 || v[1] > 90))
                return ter__err(err, TER_ERR_FORMAT,
                                "%s:%d: geographic: latitude %g is not within -90 to 90",
                                l->path, l->line, v[1]);
            h->geo_line = l->line;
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
    return check_header(l->path, l->line, h, err);
}

/* A checked header (check_header) into an allocated grid. */
static ter_status grid_from_header(ter_grid *g, const text_header *h)
{
    ter_status s = ter_grid_create(g, h->cols, h->rows, h->dx, h->dy);
    if (s != TER_OK)
        return s;
    if (h->geo.crs != TER_CRS_NONE)
        g->geo = header_geo_sw(h); /* the header gives the file's first post: SW here */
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
    if ((s = parse_header(l, &h, 1, err)) != TER_OK ||
        (s = check_text_size(path, l->line, &h, err)) != TER_OK)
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
    if ((s = check_valid_posts(g, path, err)) != TER_OK)
        goto done;
    ter_grid_finish(g, true);
done:
    lexer_close(l);
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}

ter_status ter_save_text(const ter_grid *g, const char *path, ter_error *err)
{
    fio_file out;
    if (fio_open(&out, path) != 0)
        return ter__err(err, TER_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
    FILE *f = out.f;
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
    if (fio_commit(&out) != 0)
        return ter__err(err, TER_ERR_IO, "%s: write failed: %s", path, strerror(errno));
    return TER_OK;
}

/* ------------------------------------------------------------ ESRI ASCII */

/* True when a .prj beside path says lon/lat (read whole, up to 1 MiB). */
static int prj_says_geographic(const char *path, int *found)
{
    *found = 0;
    size_t n = strlen(path);
    char *prj = malloc(n + 5);
    if (!prj)
        return 0;
    memcpy(prj, path, n + 1);
    char *dot = strrchr(prj, '.');
    if (dot && !strchr(dot, '/') && strlen(dot) >= 4)
        strcpy(dot, ".prj");
    else
        strcpy(prj + n, ".prj");
    FILE *pf = fopen(prj, "r");
    free(prj);
    if (!pf)
        return 0;
    *found = 1;
    const size_t cap = (size_t)1 << 20;
    char *t = malloc(cap + 1);
    if (!t) {
        fclose(pf);
        return 0;
    }
    size_t len = fread(t, 1, cap, pf);
    fclose(pf);
    t[len] = '\0';
    int geographic = strstr(t, "GEOGCS") && !strstr(t, "PROJCS");
    if (!geographic && !strstr(t, "PROJCS") && strstr(t, "Projection") &&
        strstr(t, "GEOGRAPHIC"))
        geographic = 1;
    free(t);
    return geographic;
}

/* An ESRI header key's value and the line it was on. */
typedef struct esri_key {
    double v;
    int line;
} esri_key;

/* The ESRI ASCII header, checked (sizes, georeference, spacing, the file's
 * size); l is left at the first data line. */
static ter_status esri_read_header(lexer *l, text_header *h, ter_error *err)
{
    const char *path = l->path;
    ter_status s;
        esri_key ncols = {0, 0}, nrows = {0, 0}, xll = {NAN, 0}, yll = {NAN, 0}, cs = {0, 0},
             dxs = {0, 0}, dys = {0, 0};
    double nodata = 0;
    int center = 0, has_nd = 0;
    for (;;) {
        long pos = ftell(l->f);
        int saved_line = l->line;
        if (!next_line(l)) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: truncated header", path, l->line);
            return s;
        }
        char key[32];
        double v;
        int used = 0;
        if (sscanf(l->buf, " %31s %lf%n", key, &v, &used) != 2 || isdigit((unsigned char)key[0]) ||
            key[0] == '-' || key[0] == '.') {
            if (pos < 0 || fseek(l->f, pos, SEEK_SET) != 0) {
                s = ter__err(err, TER_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
                return s;
            }
            l->line = saved_line;
            break;
        }
        for (char *k = key; *k; k++)
            *k = (char)tolower((unsigned char)*k);
        /* The whole value is the number: "yllcorner 2orner000" is not 2. */
        const char *rest = l->buf + used;
        while (isspace((unsigned char)*rest))
            rest++;
        if (*rest) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: %s: characters after the number",
                         path, l->line, key);
            return s;
        }
        if (!isfinite(v)) {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: %s: not a finite number", path, l->line,
                         key);
            return s;
        }
        esri_key here = {v, l->line};
        if (!strcmp(key, "ncols"))
            ncols = here;
        else if (!strcmp(key, "nrows"))
            nrows = here;
        else if (!strcmp(key, "xllcorner"))
            xll = here;
        else if (!strcmp(key, "yllcorner"))
            yll = here;
        else if (!strcmp(key, "xllcenter")) {
            xll = here;
            center = 1;
        } else if (!strcmp(key, "yllcenter")) {
            yll = here;
            center = 1;
        } else if (!strcmp(key, "cellsize"))
            cs = here;
        else if (!strcmp(key, "dx"))
            dxs = here;
        else if (!strcmp(key, "dy"))
            dys = here;
        else if (!strcmp(key, "nodata_value")) {
            nodata = v;
            has_nd = 1;
        } else {
            s = ter__err(err, TER_ERR_FORMAT, "%s:%d: unknown ESRI ASCII key '%s'", path,
                         l->line, key);
            return s;
        }
    }
    /* Sizes are whole numbers within the limits, checked as numbers before
     * any conversion to an integer. */
    const esri_key *sizes[2] = {&ncols, &nrows};
    for (int i = 0; i < 2; i++) {
        const esri_key *k = sizes[i];
        if (!(k->v >= 2 && k->v <= TER_MAX_SIDE) || k->v != floor(k->v)) {
            s = ter__err(err, TER_ERR_FORMAT,
                         "%s:%d: %s %.17g: must be a whole number from 2 to 200000 "
                         "(TER_MAX_SIDE)", path, k->line ? k->line : l->line,
                         i ? "nrows" : "ncols", k->v);
            return s;
        }
    }
    if (dxs.line == 0)
        dxs = cs;
    if (dys.line == 0)
        dys = cs;
    if (!(dxs.v > 0) || !(dys.v > 0) || isnan(xll.v) || isnan(yll.v)) {
        s = ter__err(err, TER_ERR_FORMAT,
                     "%s:%d: header needs ncols, nrows >= 2, xll/yll and a positive cellsize",
                     path, l->line);
        return s;
    }
    memset(h, 0, sizeof *h);
    h->cols = (int)ncols.v;
    h->rows = (int)nrows.v;
    h->north_first = 1;
    h->has_nodata = has_nd;
    h->nodata = nodata;
    /* Geographic when the .prj says so, or when the numbers can only be degrees. */
    int have_prj;
    int geographic = prj_says_geographic(path, &have_prj);
    if (!have_prj)
        geographic = fabs(xll.v) <= 360 && fabs(yll.v) <= 90 && dxs.v < 1 && dys.v < 1;
    double e0 = center ? xll.v : xll.v + 0.5 * dxs.v, n0 = center ? yll.v : yll.v + 0.5 * dys.v;
    h->geo.crs = geographic ? TER_CRS_GEOGRAPHIC : TER_CRS_PROJECTED;
    h->geo.east0 = e0;
    h->geo.north0 = n0 + (h->rows - 1) * dys.v; /* the first post of the file is the NW one */
    h->geo.step_e = dxs.v;
    h->geo.step_n = dys.v;
    /* The line named for a bad georeference: the cellsize's, else the origin's. */
    h->geo_line = dxs.line ? dxs.line : xll.line;
    snprintf(h->geo.name, sizeof h->geo.name, "%s",
             geographic ? "geographic lon/lat" : "projected");
    if (!geographic) {
        h->dx = dxs.v;
        h->dy = dys.v;
    }
    if ((s = check_header(path, ncols.line, h, err)) != TER_OK ||
        (s = check_text_size(path, ncols.line, h, err)) != TER_OK)
        return s;
    return TER_OK;
}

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
    text_header h;
    if ((s = esri_read_header(l, &h, err)) != TER_OK)
        goto done;
    if ((s = grid_from_header(g, &h)) != TER_OK) {
        ter__err(err, s, "%s: cannot allocate %d x %d grid", path, h.cols, h.rows);
        goto done;
    }
    const long ncol = h.cols, nrow = h.rows;
    /* Values: free-form whitespace-separated, rows north first. */
    long total = ncol * nrow, k = 0;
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
            long i = k / ncol, c = k % ncol;
            g->elev[(nrow - 1 - i) * ncol + c] = file_value(&h, v);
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
    if ((s = check_valid_posts(g, path, err)) != TER_OK)
        goto done;
    ter_grid_finish(g, true);
done:
    lexer_close(l);
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}

/* ------------------------------------------------------------- raw float */

ter_status ter_load_raw(ter_grid *g, const char *path, const ter_raw_desc *d, ter_error *err)
{
    memset(g, 0, sizeof *g);
    const char *why = size_problem(d->cols, d->rows);
    if (why || (why = spacing_problem(d->dx, d->dy)) != NULL)
        return ter__err(err, TER_ERR_ARG, "%s: raw grid of %d x %d posts, dx %g m, dy %g m: %s",
                        path, d->cols, d->rows, d->dx, d->dy, why);
    FILE *f = fopen(path, "rb");
    if (!f)
        return ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
    long size = -1;
    if (fseek(f, 0, SEEK_END) == 0)
        size = ftell(f);
    if (size < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return ter__err(err, TER_ERR_IO, "%s: cannot tell its size: %s", path, strerror(errno));
    }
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
    ter_status vs = check_valid_posts(g, path, err);
    if (vs != TER_OK) {
        ter_grid_free(g);
        return vs;
    }
    ter_grid_finish(g, true);
    return TER_OK;
}

/* FILE.hdr beside a raw file, in text-grid header syntax (no data). */
static ter_status load_raw_sidecar(ter_grid *g, const char *path, ter_error *err)
{
    size_t n = strlen(path);
    char *hdr = malloc(n + 5);
    lexer *l = calloc(1, sizeof *l);
    if (!l || !hdr) {
        free(l);
        free(hdr);
        return ter__err(err, TER_ERR_NOMEM, "%s: out of memory", path);
    }
    memcpy(hdr, path, n);
    memcpy(hdr + n, ".hdr", 5);
    l->path = hdr;
    l->f = fopen(hdr, "r");
    if (!l->f) {
        ter_status s = ter__err(err, TER_ERR_FORMAT,
                                "%s: raw float32 needs a sidecar %s (cols, rows, dx, dy ...)",
                                path, hdr);
        lexer_close(l);
        free(hdr);
        return s;
    }
    text_header h;
    ter_status s = parse_header(l, &h, 0, err); /* checks sizes, georeference, spacing */
    lexer_close(l);
    free(hdr);
    if (s != TER_OK)
        return s;
    ter_raw_desc d = {h.cols, h.rows, h.dx, h.dy, h.north_first != 0, h.depth_positive != 0,
                      h.has_nodata != 0, h.nodata};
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
/* GDAL's own messages, collected instead of printed (CPLPushErrorHandlerEx,
 * this thread only): the first failure is kept and told as "file: ...",
 * folded onto one line. */
typedef struct gdal_msgs {
    char first[400];
} gdal_msgs;

static void CPL_STDCALL gdal_collect(CPLErr cls, CPLErrorNum num, const char *msg)
{
    (void)num;
    gdal_msgs *m = CPLGetErrorHandlerUserData();
    if (!m || cls < CE_Failure || m->first[0] || !msg)
        return;
    char flat[sizeof m->first];
    snprintf(flat, sizeof flat, "%s", msg);
    for (char *p = flat; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    snprintf(m->first, sizeof m->first, "%s", flat);
}

static const char *gdal_reason(const gdal_msgs *m, const char *fallback)
{
    return m->first[0] ? m->first : fallback;
}

/* GDAL's last message on this thread (whatever handler the caller pushed),
 * on one line. */
static const char *gdal_last_msg(void)
{
    static _Thread_local char flat[400];
    const char *m = CPLGetLastErrorMsg();
    snprintf(flat, sizeof flat, "%s", m && *m ? m : "unknown error");
    for (char *p = flat; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    return flat;
}

/* Total size of the files a dataset reads (a VRT's sources included); -1
 * when there are none or any of them cannot be told (an in-memory dataset,
 * a /vsi path, a network source). */
static long gdal_files_size(GDALDatasetH ds)
{
    char **files = GDALGetFileList(ds);
    if (!files)
        return -1;
    long total = 0;
    for (int i = 0; files[i]; i++) {
        long n = file_size(files[i]);
        if (n < 0) {
            total = -1;
            break;
        }
        total += n;
    }
    if (!files[0])
        total = -1; /* an in-memory dataset (the mosaic's): nothing to compare */
    CSLDestroy(files);
    return total;
}

/* A raster's declared size against the limits and against its files: a
 * grid over 64 MiB (9 bytes a post) may need at most TER_MAX_RATIO bytes of
 * memory a byte of file, far beyond real compressed bathymetry, so that a
 * sparse or corrupt 134-byte TIFF cannot ask for 3.6 GB. */
static ter_status gdal_check_size(GDALDatasetH ds, const char *path, int C, int R,
                                  ter_error *err)
{
    const char *why = size_problem(C, R);
    if (why)
        return ter__err(err, TER_ERR_FORMAT, "%s: %d x %d posts: %s", path, C, R, why);
    const double need = 9.0 * C * R;
    const long have = gdal_files_size(ds);
    if (have >= 0 && need > 64.0 * 1024 * 1024 && need > (double)TER_MAX_RATIO * have)
        return ter__err(err, TER_ERR_FORMAT,
                        "%s: declares %d x %d posts (%.3g GB in memory) in %ld bytes of file: "
                        "sparse, truncated or corrupt (at most %d bytes of grid a byte of "
                        "file, TER_MAX_RATIO)",
                        path, C, R, need / 1e9, have, TER_MAX_RATIO);
    return TER_OK;
}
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
    if ((s = gdal_check_size(ds, path, C, R, err)) != TER_OK)
        goto out;
    if (GDALGetGeoTransform(ds, gt) != CE_None) {
        gt[0] = 0; gt[1] = 1; gt[2] = 0; gt[3] = 0; gt[4] = 0; gt[5] = -1;
    }
    for (int i = 0; i < 6; i++)
        if (!isfinite(gt[i])) {
            s = ter__err(err, TER_ERR_FORMAT,
                         "%s: georeference: the geotransform's %s is not a finite number",
                         path, i == 1 || i == 5 ? "pixel size" : i == 0 || i == 3 ? "origin"
                                                                                : "rotation");
            goto out;
        }
    if (gt[1] == 0 || gt[5] == 0) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: georeference: a pixel size of 0", path);
        goto out;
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
        s = ter__err(err, TER_ERR_FORMAT, "%s: read failed: %s", path, gdal_last_msg());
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
    const char *why = georef_problem(&g->geo, C, R);
    if (why) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: georeference: %s", path, why);
        goto out;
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
    if ((why = spacing_problem(g->dx, g->dy)) != NULL) {
        s = ter__err(err, TER_ERR_FORMAT, "%s: dx %g m, dy %g m: %s", path, g->dx, g->dy, why);
        goto out;
    }
    g->x0 = -0.5 * (R - 1) * g->dy;
    g->y0 = -0.5 * (C - 1) * g->dx;
    if ((s = check_valid_posts(g, path, err)) != TER_OK)
        goto out;
    ter_grid_finish(g, true);
out:
    if (s != TER_OK)
        ter_grid_free(g);
    return s;
}

/* AAIGrid reads an all-integer grid as Int32 and wraps a post beyond it
 * without a word (4294967396 reads as 100): opened as Float64, every post
 * is the number the file has, and the posts' check (check_valid_posts)
 * refuses one beyond any elevation. Other drivers open as they are (an open
 * option they do not know would be a warning). */
void *ter__gdal_open(const char *path)
{
    const char *const float64[] = {"DATATYPE=Float64", NULL};
    GDALDriverH drv = GDALIdentifyDriverEx(path, GDAL_OF_RASTER, NULL, NULL);
    const char *name = drv ? GDALGetDriverShortName(drv) : NULL;
    const int aaigrid = name && strcmp(name, "AAIGrid") == 0;
    return GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, aaigrid ? float64 : NULL,
                      NULL);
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
    gdal_msgs msgs = {""};
    CPLPushErrorHandlerEx(gdal_collect, &msgs);
    CPLErrorReset();
    GDALDatasetH ds = ter__gdal_open(path);
    if (!ds) {
        ter_status s = ter__err(err, TER_ERR_FORMAT, "%s: cannot read: %s", path,
                                gdal_reason(&msgs, "not a recognised raster"));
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
    /* GDAL's ESRI ASCII driver wraps sizes beyond an int (ncols 4294967298
     * reads as 2) and takes any cellsize: the built-in header check first. */
    if (ends_with(path, ".asc") || strncasecmp(magic, "ncols", 5) == 0) {
        lexer *l = calloc(1, sizeof *l);
        if (!l)
            return ter__err(err, TER_ERR_NOMEM, "%s: out of memory", path);
        l->path = path;
        l->f = fopen(path, "r");
        text_header h;
        ter_status s = l->f ? esri_read_header(l, &h, err)
                            : ter__err(err, TER_ERR_IO, "%s: %s", path, strerror(errno));
        lexer_close(l);
        if (s != TER_OK)
            return s;
    }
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
