/* SPDX-License-Identifier: MIT
 * ter_grid.c: grid storage, data hygiene, normals and queries. */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* madvise(MADV_HUGEPAGE) */
#endif
#include "ter.h"
#include "ter_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* Zeroed storage for a grid array. Big arrays (the 4097^2 bay is 151 MB)
 * are 2 MiB aligned and marked for transparent huge pages where Linux
 * offers them: first touch then faults 512x fewer pages, which on the dev VM
 * was a quarter of the bay's generation time. Freed with free(). */
static void *grid_calloc(size_t n, size_t size)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const size_t big = (size_t)8 << 20, align = (size_t)2 << 20;
    if (size && n <= SIZE_MAX / size && n * size >= big) {
        size_t bytes = (n * size + align - 1) / align * align;
        void *p = NULL;
        if (posix_memalign(&p, align, bytes) != 0)
            return NULL;
        (void)madvise(p, bytes, MADV_HUGEPAGE);
        memset(p, 0, n * size);
        return p;
    }
#endif
    return calloc(n, size);
}

ter_status ter_grid_create(ter_grid *g, int cols, int rows, double dx, double dy)
{
    memset(g, 0, sizeof *g);
    if (cols < 2 || rows < 2 || cols > TER_MAX_SIDE || rows > TER_MAX_SIDE || !(dx > 0) ||
        !(dy > 0) || (long)cols * rows > TER_MAX_POSTS)
        return TER_ERR_ARG;
    size_t n = (size_t)cols * (size_t)rows;
    g->elev = grid_calloc(n, sizeof *g->elev);
    g->nrm = grid_calloc(2 * n, sizeof *g->nrm);
    g->flags = grid_calloc(n, 1);
    if (!g->elev || !g->nrm || !g->flags) {
        ter_grid_free(g);
        return TER_ERR_NOMEM;
    }
    g->cols = cols;
    g->rows = rows;
    g->dx = dx;
    g->dy = dy;
    g->x0 = -0.5 * (rows - 1) * dy;
    g->y0 = -0.5 * (cols - 1) * dx;
    g->geo.crs = TER_CRS_NONE;
    g->geo.step_e = dx;
    g->geo.step_n = dy;
    snprintf(g->geo.name, sizeof g->geo.name, "local metres");
    return TER_OK;
}

void ter_grid_free(ter_grid *g)
{
    free(g->elev);
    free(g->nrm);
    free(g->flags);
    memset(g, 0, sizeof *g);
}

ter_status ter_grid_flat(ter_grid *g, int cols, int rows, double dx, double dy, double depth)
{
    ter_status s = ter_grid_create(g, cols, rows, dx, dy);
    if (s != TER_OK)
        return s;
    size_t n = (size_t)cols * rows;
    for (size_t i = 0; i < n; i++)
        g->elev[i] = (float)-depth;
    snprintf(g->report.format, sizeof g->report.format, "flat");
    ter_grid_finish(g, false);
    return TER_OK;
}

/* Voids: every pass gives each void post with at least one valid 8-neighbour
 * the mean of its valid neighbours, so the fill diffuses inward from the rim.
 *
 * Done breadth-first, in O(posts): a void is filled in pass d where d is its
 * 8-connected distance to the nearest valid post, from the neighbours valid
 * before that pass, i.e. those at distance < d, all final once pass d-1 is
 * written. So each pass visits only its own frontier (the voids next to the
 * last pass), computes all its values from the state before the pass and then
 * writes them: the same floats, summed in the same order, as sweeping every
 * remaining void each pass (which cost voids x passes: 65 s for a 2000^2 grid
 * with one valid post). A void is queued once; bit 0x80 of its flags marks
 * it queued meanwhile. */
#define FILL_QUEUED 0x80

static float void_mean(const ter_grid *g, long i)
{
    const int R = g->rows, C = g->cols;
    const int r = (int)(i / C), c = (int)(i % C);
    double s = 0;
    int cnt = 0;
    for (int dr = -1; dr <= 1; dr++)
        for (int dc = -1; dc <= 1; dc++) {
            int rr = r + dr, cc = c + dc;
            if ((dr || dc) && rr >= 0 && rr < R && cc >= 0 && cc < C) {
                float v = g->elev[(long)rr * C + cc];
                if (isfinite(v)) {
                    s += v;
                    cnt++;
                }
            }
        }
    return cnt ? (float)(s / cnt) : NAN;
}

/* Queue the void 8-neighbours of post i not queued yet; returns the new tail. */
static long queue_void_neighbours(ter_grid *g, long i, long *queue, long tail)
{
    const int R = g->rows, C = g->cols;
    const int r = (int)(i / C), c = (int)(i % C);
    for (int dr = -1; dr <= 1; dr++)
        for (int dc = -1; dc <= 1; dc++) {
            int rr = r + dr, cc = c + dc;
            if ((dr || dc) && rr >= 0 && rr < R && cc >= 0 && cc < C) {
                long j = (long)rr * C + cc;
                if (!isfinite(g->elev[j]) && !(g->flags[j] & FILL_QUEUED)) {
                    g->flags[j] |= FILL_QUEUED;
                    queue[tail++] = j;
                }
            }
        }
    return tail;
}

/* At most max_passes passes (ter_grid_finish: all of them); posts beyond
 * stay NaN, still flagged TER_POST_FILLED and counted. */
void ter__fill_voids(ter_grid *g, int max_passes)
{
    const long N = (long)g->rows * g->cols;
    long nvoid = 0;
    for (long i = 0; i < N; i++)
        if (!isfinite(g->elev[i])) {
            g->flags[i] |= TER_POST_FILLED;
            nvoid++;
        }
    g->report.voids_filled = nvoid;
    g->report.void_passes = 0;
    if (nvoid == 0)
        return;
    if (nvoid == N) {
        if (max_passes != INT_MAX)
            return; /* bounded: no data within reach, the caller fills */
        for (long i = 0; i < N; i++)
            g->elev[i] = 0.0f;
        g->report.void_passes = 1;
        return;
    }
    long *queue = malloc(sizeof *queue * (size_t)nvoid);
    float *val = malloc(sizeof *val * (size_t)nvoid);
    if (!queue || !val) { /* fall back: zero */
        for (long i = 0; i < N; i++)
            if (!isfinite(g->elev[i]))
                g->elev[i] = 0.0f;
        free(queue);
        free(val);
        return;
    }
    /* The first frontier: voids with a valid neighbour, in post order. */
    long tail = 0;
    for (long i = 0; i < N; i++)
        if (isfinite(g->elev[i]))
            tail = queue_void_neighbours(g, i, queue, tail);
    long head = 0;
    while (head < tail && g->report.void_passes < max_passes) {
        const long end = tail;
        for (long k = head; k < end; k++)
            val[k - head] = void_mean(g, queue[k]);
        for (long k = head; k < end; k++)
            g->elev[queue[k]] = val[k - head];
        for (long k = head; k < end; k++)
            tail = queue_void_neighbours(g, queue[k], queue, tail);
        head = end;
        g->report.void_passes++;
    }
    for (long k = 0; k < tail; k++)
        g->flags[queue[k]] &= (uint8_t)~FILL_QUEUED;
    free(queue);
    free(val);
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* Spikes: a post is an outlier when it differs from the median of its 7x7
 * window by more than max(150 m, 10 x 1.4826 x MAD) of that window. A cheap
 * pre-test (|z - mean of 3x3 ring| > 100 m) keeps big grids fast. Clusters up
 * to about 20 posts (the GEBCO 2021 Elkhorn Slough artifact is ~15) stay a
 * minority of the 49-post window, so the median is not pulled. */
static long fix_spikes_pass(ter_grid *g)
{
    const int R = g->rows, C = g->cols, W = 3;
    if (R < 2 * W + 1 || C < 2 * W + 1)
        return 0;
    float win[49], dev[49];
    long fixed = 0;
    float *out = NULL;
    long *where = NULL;
    size_t cap = 0, n = 0;
    for (int r = 0; r < R; r++)
        for (int c = 0; c < C; c++) {
            float z = g->elev[(long)r * C + c];
            double s = 0;
            int cnt = 0;
            for (int dr = -1; dr <= 1; dr++)
                for (int dc = -1; dc <= 1; dc++) {
                    int rr = r + dr, cc = c + dc;
                    if ((dr || dc) && rr >= 0 && rr < R && cc >= 0 && cc < C) {
                        s += g->elev[(long)rr * C + cc];
                        cnt++;
                    }
                }
            if (fabs(z - s / cnt) <= 100.0)
                continue;
            int k = 0;
            for (int dr = -W; dr <= W; dr++)
                for (int dc = -W; dc <= W; dc++) {
                    int rr = r + dr, cc = c + dc;
                    if (rr >= 0 && rr < R && cc >= 0 && cc < C)
                        win[k++] = g->elev[(long)rr * C + cc];
                }
            qsort(win, (size_t)k, sizeof win[0], cmp_float);
            float med = win[k / 2];
            for (int i = 0; i < k; i++)
                dev[i] = fabsf(win[i] - med);
            qsort(dev, (size_t)k, sizeof dev[0], cmp_float);
            double mad = 1.4826 * dev[k / 2];
            double thr = fmax(150.0, 10.0 * mad);
            if (fabs(z - med) > thr) {
                if (n == cap) {
                    cap = cap ? 2 * cap : 64;
                    float *o2 = realloc(out, cap * sizeof *out);
                    long *w2 = realloc(where, cap * sizeof *where);
                    if (!o2 || !w2) {
                        free(o2 ? o2 : out);
                        free(w2 ? w2 : where);
                        return fixed;
                    }
                    out = o2;
                    where = w2;
                }
                out[n] = med;
                where[n] = (long)r * C + c;
                n++;
            }
        }
    for (size_t i = 0; i < n; i++) {
        g->elev[where[i]] = out[i];
        g->flags[where[i]] |= TER_POST_SPIKE;
        fixed++;
    }
    free(out);
    free(where);
    return fixed;
}

/* Passes until nothing changes (at most 4): a post inside a cluster passes
 * the 3x3 pre-test until its neighbours are fixed. */
void ter__fix_spikes(ter_grid *g)
{
    long total = 0, n;
    for (int pass = 0; pass < 4 && (n = fix_spikes_pass(g)) > 0; pass++)
        total += n;
    g->report.spikes_fixed = total;
}

/* Normals from the four facets around each post (the thesis's
 * compute_bay_normals): the cross products of consecutive neighbour vectors,
 * summed and normalised. In (north, east, up) coordinates; stored as the
 * north and east parts of the world-frame unit normal (whose z = -up). */
/* One post, any position (edges mirror their missing neighbours). */
static void normal_post(ter_grid *g, int r, int c)
{
    const int R = g->rows, C = g->cols;
    const double dx = g->dx, dy = g->dy;
    {
        const float *row = g->elev + (long)r * C;
        const float *up = r + 1 < R ? row + C : NULL;
        const float *dn = r > 0 ? row - C : NULL;
        {
            double z = row[c];
            /* neighbour height differences; missing neighbours mirror */
            double hn = up ? up[c] - z : (dn ? z - dn[c] : 0);
            double hs = dn ? dn[c] - z : -hn;
            double he = c + 1 < C ? row[c + 1] - z : (c > 0 ? z - row[c - 1] : 0);
            double hw = c > 0 ? row[c - 1] - z : -he;
            /* facet normals (n, e, u) of the four quadrants:
             * N x E style cross products of (dy,0,hn) and (0,dx,he) etc. */
            double nn = 0, ne = 0, nu = 0;
            /* NE quadrant: a=(dy,0,hn) north, b=(0,dx,he) east; b x a gives up */
            nn += -hn * dx; ne += -he * dy; nu += dx * dy;
            /* NW: north (dy,0,hn), west (0,-dx,hw) */
            nn += -hn * dx; ne += hw * dy; nu += dx * dy;
            /* SE: south (-dy,0,hs), east (0,dx,he) */
            nn += hs * dx; ne += -he * dy; nu += dx * dy;
            /* SW */
            nn += hs * dx; ne += hw * dy; nu += dx * dy;
            double len = sqrt(nn * nn + ne * ne + nu * nu);
            nn /= len;
            ne /= len;
            long i = (long)r * C + c;
            g->nrm[2 * i] = (int16_t)lrint(nn * 32767.0);
            g->nrm[2 * i + 1] = (int16_t)lrint(ne * 32767.0);
        }
    }
}

/* Interior posts have all four neighbours, and the four facet normals sum to
 * (2 dx (s - n), 2 dy (w - e), 4 dx dy) with n, s, e, w the neighbours'
 * heights: a straight float loop the compiler vectorises. Rounding is to
 * nearest, ties away from zero (the edge path's lrint rounds ties to even;
 * the two differ only on exact ties). */
void ter__compute_normals(ter_grid *g, int r_lo, int r_hi)
{
    const int R = g->rows, C = g->cols;
    const float dx = (float)g->dx, dy = (float)g->dy, nu = 2.0f * dx * dy;
    for (int r = r_lo; r < r_hi; r++) {
        if (r == 0 || r == R - 1 || C < 3) {
            for (int c = 0; c < C; c++)
                normal_post(g, r, c);
            continue;
        }
        const float *row = g->elev + (long)r * C, *up = row + C, *dn = row - C;
        int16_t *out = g->nrm + 2 * (long)r * C;
        normal_post(g, r, 0);
        for (int c = 1; c < C - 1; c++) {
            float a = dx * (dn[c] - up[c]), b = dy * (row[c - 1] - row[c + 1]);
            float inv = 32767.0f / sqrtf(a * a + b * b + nu * nu);
            float qa = a * inv, qb = b * inv;
            out[2 * c] = (int16_t)(qa + (qa >= 0 ? 0.5f : -0.5f));
            out[2 * c + 1] = (int16_t)(qb + (qb >= 0 ? 0.5f : -0.5f));
        }
        normal_post(g, r, C - 1);
    }
}

void ter__finish_range(ter_grid *g)
{
    long n = (long)g->rows * g->cols, land = 0;
    float lo = INFINITY, hi = -INFINITY;
    for (long i = 0; i < n; i++) {
        float z = g->elev[i];
        if (z < lo)
            lo = z;
        if (z > hi)
            hi = z;
        if (z > 0.0f) {
            g->flags[i] |= TER_POST_LAND;
            land++;
        } else {
            g->flags[i] &= (uint8_t)~TER_POST_LAND;
        }
    }
    g->emin = lo;
    g->emax = hi;
    g->report.land_posts = land;
}

void ter_grid_finish(ter_grid *g, bool spikes)
{
    ter__fill_voids(g, INT_MAX);
    if (spikes)
        ter__fix_spikes(g);
    ter__finish_range(g);
    ter__compute_normals(g, 0, g->rows);
}

double ter_post_depth(const ter_grid *g, int row, int col)
{
    return -(double)g->elev[(long)row * g->cols + col];
}

void ter_post_normal(const ter_grid *g, int row, int col, float n[3])
{
    long i = (long)row * g->cols + col;
    float a = g->nrm[2 * i] * (1.0f / 32767.0f), b = g->nrm[2 * i + 1] * (1.0f / 32767.0f);
    float s = 1.0f - a * a - b * b;
    n[0] = a;
    n[1] = b;
    n[2] = -sqrtf(s > 0 ? s : 0);
}

/* ---------------------------------------------------------------- queries */

/* The cell bilinear interpolation uses for fractional post coordinates
 * (fr, fc): floor, clamped to the last cell. */
static void cell_index(const ter_grid *g, double fr, double fc, int *row, int *col)
{
    int r = (int)floor(fr), c = (int)floor(fc);
    if (r > g->rows - 2)
        r = g->rows - 2;
    if (c > g->cols - 2)
        c = g->cols - 2;
    if (r < 0)
        r = 0;
    if (c < 0)
        c = 0;
    *row = r;
    *col = c;
}

void ter_cell_read(const ter_grid *g, int row, int col, ter_cell *cell)
{
    const float *p = g->elev + (long)row * g->cols + col;
    cell->row = row;
    cell->col = col;
    cell->z[0] = p[0];
    cell->z[1] = p[1];
    cell->z[2] = p[g->cols];
    cell->z[3] = p[g->cols + 1];
    ter_post_normal(g, row, col, cell->n[0]);
    ter_post_normal(g, row, col + 1, cell->n[1]);
    ter_post_normal(g, row + 1, col, cell->n[2]);
    ter_post_normal(g, row + 1, col + 1, cell->n[3]);
}

/* The bilinear blend of the four posts (elevation, positive up). */
static double blend(double z00, double z01, double z10, double z11, double tr, double tc)
{
    return (z00 * (1 - tc) + z01 * tc) * (1 - tr) + (z10 * (1 - tc) + z11 * tc) * tr;
}

/* The cell's depth and normal at (tr, tc) from its corner post. */
static double cell_eval(const ter_cell *cell, double tr, double tc, float n[3])
{
    const double e = blend(cell->z[0], cell->z[1], cell->z[2], cell->z[3], tr, tc);
    const float *a = cell->n[0], *b = cell->n[1], *cc = cell->n[2], *d = cell->n[3];
    double len = 0, v[3];
    for (int k = 0; k < 3; k++) {
        v[k] = (a[k] * (1 - tc) + b[k] * tc) * (1 - tr) + (cc[k] * (1 - tc) + d[k] * tc) * tr;
        len += v[k] * v[k];
    }
    len = sqrt(len);
    for (int k = 0; k < 3; k++)
        n[k] = (float)(v[k] / len);
    return -e;
}

double ter_cell_depth_normal(const ter_cell *cell, double fr, double fc, float n[3])
{
    return cell_eval(cell, fr - cell->row, fc - cell->col, n);
}

/* The pager's cells (ter_page.c): the same arithmetic as ter_cell_depth_normal
 * from the cell's row and column and the fractions within it, so that a paged
 * floor gives the grid's numbers bit for bit. */
double ter__bilinear_at(const ter_grid *g, int r, int c, double tr, double tc, float *n)
{
    if (!n) {
        const float *p = g->elev + (long)r * g->cols + c;
        return -blend(p[0], p[1], p[g->cols], p[g->cols + 1], tr, tc);
    }
    ter_cell cell;
    ter_cell_read(g, r, c, &cell);
    return cell_eval(&cell, tr, tc, n);
}

static double bilinear(const ter_grid *g, double fr, double fc, float *n)
{
    int r, c;
    cell_index(g, fr, fc, &r, &c);
    if (n) {
        ter_cell cell;
        ter_cell_read(g, r, c, &cell);
        return ter_cell_depth_normal(&cell, fr, fc, n);
    }
    const float *p = g->elev + (long)r * g->cols + c;
    return -blend(p[0], p[1], p[g->cols], p[g->cols + 1], fr - r, fc - c);
}

double ter_depth(const ter_grid *g, double x, double y)
{
    double fr = (x - g->x0) / g->dy, fc = (y - g->y0) / g->dx;
    if (!(fr >= 0 && fr <= g->rows - 1 && fc >= 0 && fc <= g->cols - 1))
        return NAN;
    return bilinear(g, fr, fc, NULL);
}

void ter_cell_coords(const ter_grid *g, double x, double y, double *fr, double *fc, int *row,
                     int *col)
{
    double r = (x - g->x0) / g->dy, c = (y - g->y0) / g->dx;
    if (!(r >= 0))
        r = 0;
    if (r > g->rows - 1)
        r = g->rows - 1;
    if (!(c >= 0))
        c = 0;
    if (c > g->cols - 1)
        c = g->cols - 1;
    *fr = r;
    *fc = c;
    cell_index(g, r, c, row, col);
}

double ter_depth_normal(const ter_grid *g, double x, double y, float n[3])
{
    double fr, fc;
    int r, c;
    ter_cell_coords(g, x, y, &fr, &fc, &r, &c);
    return bilinear(g, fr, fc, n);
}

bool ter_ray(const ter_grid *g, const double o[3], const double d[3], double max_dist,
             double *dist)
{
    double step = 0.25 * fmin(g->dx, g->dy);
    double f0 = o[2] - ter_depth(g, o[0], o[1]); /* > 0: below the floor */
    if (!isfinite(f0) || !(max_dist > 0))
        return false;
    if (f0 >= 0) {
        *dist = 0;
        return true;
    }
    double t0 = 0, t = 0;
    while (t < max_dist) {
        t0 = t;
        t = fmin(t + step, max_dist);
        double z = ter_depth(g, o[0] + d[0] * t, o[1] + d[1] * t);
        if (!isfinite(z))
            return false; /* left the grid */
        double f = o[2] + d[2] * t - z;
        if (f >= 0) {
            double a = t0, b = t;
            while (b - a > 1e-3) {
                double m = 0.5 * (a + b);
                double fm = o[2] + d[2] * m - ter_depth(g, o[0] + d[0] * m, o[1] + d[1] * m);
                if (fm >= 0)
                    b = m;
                else
                    a = m;
            }
            *dist = b;
            return true;
        }
    }
    return false;
}
