/* SPDX-License-Identifier: MIT
 * ter_vtra.c: the Variable Terrain Resolution Algorithm.
 *
 * Layout (all in grid posts; one axis shown, the other is the same):
 *
 *   level k has step s_k = M * 2^k and a block of 2*r0 posts at indices
 *   b_k .. b_k + 2r0 - 1 (in units of s_k), so post coordinate = index * s_k.
 *   Level k >= 1 leaves out the r0 x r0 posts of its lattice that fall inside
 *   level k-1's block (the "inner horizon blocking" of the thesis), so it
 *   holds 3 r0^2 posts and the core 4 r0^2: V = r0^2 (3L + 1) exactly, with
 *   no extra seam vertex at all.
 *
 *   Placement is geographic: b_k = round(p / s_k) - r0 for the (clamped)
 *   observer p, so every vertex is a grid post whose index is a multiple of
 *   its level's step, and nothing swims. The outer block is clamped inside
 *   the grid; each finer block is clamped to leave at least one coarse post
 *   between it and its parent's edge (b_k in [2 b_{k+1} + 1, 2 b_{k+1} + 2r0 - 2]).
 *
 *   Seams: between the outer boundary loop of level k-1 (fine posts) and the
 *   loop of level-k posts just outside the hole (coarse posts) lies a square
 *   annulus. It is cut into four trapezoids at the corners, and each
 *   trapezoid is zipped: two parallel chains merged in order of their segment
 *   midpoints, one triangle per chain segment. Every fine boundary edge and
 *   every coarse loop edge is then used by exactly one seam triangle and one
 *   cell triangle, and no vertex lies inside another edge: no crack, no
 *   T-junction, whatever the morph factor.
 *
 *   Buffers: each level has a fixed vertex range, triangle range (its cells,
 *   then the seam with the level inside it) and block range, so the
 *   incremental update rewrites only the levels that moved.
 *
 *   Morphing: a vertex of level k < L-1 has a coarse target z1: its own depth
 *   on even/even posts, the mean of its two coarse neighbours on edge posts,
 *   and the mean along the cell diagonal (the one the coarse level draws) on
 *   odd/odd posts. morph = clamp((d - (r0 - 1.5 - w)) / w), with d the
 *   Chebyshev distance from the observer in level steps and w = band * r0:
 *   1 on every boundary post (which is always at d >= r0 - 1.5), and a
 *   continuous function of the observer's position, so there is no pop.
 */
#include "ter.h"
#include "ter_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TILE 4 /* cells per block side */
#define ZCH 12 /* seam triangles per block */
enum { TER_VERT_SECTOR = 2 };

ter_vtra_params ter_vtra_default(void)
{
    ter_vtra_params p = {256, 4, 1, true, 0.3f};
    return p;
}

static int is_pow2(long x) { return x > 0 && (x & (x - 1)) == 0; }

long ter_vtra_formula(int horizon, int levels, int max_res)
{
    if (levels < 1 || levels > 30 || max_res < 1)
        return 0;
    long den = (long)max_res << (levels - 1);
    long r0 = horizon / den;
    return r0 * r0 * (3L * levels + 1);
}

static ter_status check_params(const ter_vtra_params *p, int *r0)
{
    if (!is_pow2(p->horizon) || p->levels < 1 || p->levels > TER_MAX_LEVELS ||
        !is_pow2(p->max_res) || p->horizon > (1 << 20))
        return TER_ERR_ARG;
    long den = (long)p->max_res << (p->levels - 1);
    if (p->horizon / den < 2 || p->horizon % den)
        return TER_ERR_ARG;
    *r0 = (int)(p->horizon / den);
    if (p->morph && !(p->morph_band > 0 && p->morph_band <= 1))
        return TER_ERR_ARG;
    return TER_OK;
}

static int tiles_per_side(int r0) { return (2 * r0 - 1 + TILE - 1) / TILE; }
/* seam blocks per side: each side has (2 r0 - 1) + (r0 + 1) = 3 r0 triangles */
static int seam_blocks(int r0) { return (3 * r0 + ZCH - 1) / ZCH; }

static void layout(int r0, int L, uint32_t *vb, uint32_t *tb, uint32_t *bb)
{
    uint32_t n = 2u * (uint32_t)r0;
    uint32_t cells_core = (n - 1) * (n - 1), cells_ring = cells_core - (uint32_t)(r0 + 1) * (r0 + 1);
    uint32_t seam = 4 * (n - 1) + 4 * (uint32_t)(r0 + 1);
    uint32_t tps = (uint32_t)tiles_per_side(r0);
    vb[0] = tb[0] = bb[0] = 0;
    for (int k = 0; k < L; k++) {
        vb[k + 1] = vb[k] + (k == 0 ? n * n : 3u * (uint32_t)r0 * (uint32_t)r0);
        tb[k + 1] = tb[k] + (k == 0 ? 2 * cells_core : 2 * cells_ring + seam);
        bb[k + 1] = bb[k] + tps * tps + (k == 0 ? 0 : 4u * (uint32_t)seam_blocks(r0));
    }
}

ter_status ter_vtra_capacity(const ter_vtra_params *p, size_t *verts, size_t *tris,
                             size_t *blocks)
{
    int r0;
    if (check_params(p, &r0) != TER_OK)
        return TER_ERR_ARG;
    uint32_t vb[TER_MAX_LEVELS + 1], tb[TER_MAX_LEVELS + 1], bb[TER_MAX_LEVELS + 1];
    layout(r0, p->levels, vb, tb, bb);
    if (verts)
        *verts = vb[p->levels];
    if (tris)
        *tris = tb[p->levels];
    if (blocks)
        *blocks = bb[p->levels];
    return TER_OK;
}

static inline long floor_div(long a, long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
static inline long ceil_div(long a, long b) { return -floor_div(-a, b); }
static inline long clampl(long v, long lo, long hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* Placement on one axis of n posts. Returns 1 when the grid is smaller than
 * the outer block (clipped). *pp gets the clamped placement point. */
static int place_axis(int n, double p, int r0, int L, int M, int b[], double *pp)
{
    long S = (long)M << (L - 1);
    long bmax = (n - 1) / S - (2 * r0 - 1);
    int clipped = bmax < 0;
    if (!clipped) {
        double lo = (double)r0 * S, hi = (double)(bmax + r0) * S;
        p = p < lo ? lo : (p > hi ? hi : p);
    } else {
        p = p < 0 ? 0 : (p > n - 1 ? n - 1 : p);
    }
    if (!(p == p))
        p = 0.5 * (n - 1);
    *pp = p;
    long bk = lround(p / (double)S) - r0;
    if (!clipped)
        bk = clampl(bk, 0, bmax);
    b[L - 1] = (int)bk;
    for (int k = L - 2; k >= 0; k--) {
        long s = (long)M << k;
        long want = lround(p / (double)s) - r0;
        b[k] = (int)clampl(want, 2L * b[k + 1] + 1, 2L * b[k + 1] + 2 * r0 - 2);
    }
    return clipped;
}

/* Hole of level k (k >= 1) in its own block coordinates, one axis. */
static inline int hole_lo(const int b[], int k) { return (int)(ceil_div(b[k - 1], 2) - b[k]); }

typedef struct lev {
    int k, s, r0, n;       /* n = 2 r0 */
    int br, bc;            /* block origin, level units */
    int hi0, hj0;          /* hole in block coords (k >= 1), else -big */
    uint32_t vbase;
} lev;

static lev make_lev_at(const ter_mesh *m, int k, const int br[], const int bc[])
{
    lev l;
    l.k = k;
    l.s = m->p.max_res << k;
    l.r0 = m->r0;
    l.n = 2 * m->r0;
    l.br = br[k];
    l.bc = bc[k];
    if (k > 0) {
        l.hi0 = hole_lo(br, k);
        l.hj0 = hole_lo(bc, k);
    } else {
        l.hi0 = l.hj0 = -1000000;
    }
    l.vbase = m->vbase[k];
    return l;
}

static lev make_lev(const ter_mesh *m, int k) { return make_lev_at(m, k, m->br, m->bc); }

/* First vertex slot of block row i (rows in the hole are r0 shorter). */
static inline uint32_t row_base(const lev *l, int i)
{
    if (l->k == 0)
        return l->vbase + (uint32_t)(i * l->n);
    int hb = i - l->hi0;
    hb = hb < 0 ? 0 : (hb > l->r0 ? l->r0 : hb);
    return l->vbase + (uint32_t)(i * l->n - hb * l->r0);
}

static inline int in_hole(const lev *l, int i, int j)
{
    return i >= l->hi0 && i < l->hi0 + l->r0 && j >= l->hj0 && j < l->hj0 + l->r0;
}

/* Vertex index of block post (i, j) of a level (must not be in the hole). */
static inline uint32_t vidx(const lev *l, int i, int j)
{
    if (l->k == 0)
        return l->vbase + (uint32_t)(i * l->n + j);
    int hb = i - l->hi0;
    hb = hb < 0 ? 0 : (hb > l->r0 ? l->r0 : hb);
    uint32_t base = l->vbase + (uint32_t)(i * l->n - hb * l->r0);
    if (i >= l->hi0 && i < l->hi0 + l->r0 && j >= l->hj0 + l->r0)
        return base + (uint32_t)(j - l->r0);
    return base + (uint32_t)j;
}

static inline float zat(const ter_grid *g, long r, long c)
{
    r = clampl(r, 0, g->rows - 1);
    c = clampl(c, 0, g->cols - 1);
    return -g->elev[r * g->cols + c];
}

/* The morph factor from the Chebyshev distance in posts (dr, dc) to the
 * observer, at level step s: t = (d / s - a0) / w clamped, with a0 =
 * r0 - 1.5 - w. One formula for the build and the update (1/s is exact, s
 * being a power of two), so both give the same bits. */
typedef struct morph_k {
    double inv_s, a0, iw;
} morph_k;

static inline morph_k morph_consts(const ter_mesh *m, int k)
{
    morph_k c;
    double w = m->p.morph_band * m->r0;
    c.inv_s = 1.0 / (double)(m->p.max_res << k);
    c.a0 = m->r0 - 1.5 - w;
    c.iw = 1.0 / w;
    return c;
}

static inline float morph_t(const morph_k *c, double dr, double dc)
{
    double d = (dr > dc ? dr : dc) * c->inv_s;
    double t = (d - c->a0) * c->iw;
    t = t < 0 ? 0 : t;
    t = t > 1 ? 1 : t;
    return (float)t;
}

static inline float morph_of(const ter_mesh *m, int k, int row, int col)
{
    if (!m->p.morph || k >= m->p.levels - 1)
        return 0.0f;
    morph_k c = morph_consts(m, k);
    return morph_t(&c, fabs(row - m->pr), fabs(col - m->pc));
}

/* Depth gradient at post (row, col) by central differences s posts apart
 * (clamped at the grid's edge): the relief a level of step s can show. */
static inline void grad_at(const ter_grid *g, long row, long col, long s, float out[2])
{
    out[0] = (zat(g, row + s, col) - zat(g, row - s, col)) / (float)(2.0 * s * g->dy);
    out[1] = (zat(g, row, col + s) - zat(g, row, col - s)) / (float)(2.0 * s * g->dx);
}

static inline void grad_mean(const ter_grid *g, long r0, long c0, long r1, long c1, long s,
                             float out[2])
{
    float a[2], b[2];
    grad_at(g, r0, c0, s, a);
    grad_at(g, r1, c1, s, b);
    out[0] = 0.5f * (a[0] + b[0]);
    out[1] = 0.5f * (a[1] + b[1]);
}

/* The unit upward normal of the blended gradient (n ~ (gx, gy, -1)). */
static inline void vertex_normal(ter_vertex *v)
{
    const float gx = v->g0[0] + v->morph * (v->g1[0] - v->g0[0]);
    const float gy = v->g0[1] + v->morph * (v->g1[1] - v->g0[1]);
    const float inv = 1.0f / sqrtf(gx * gx + gy * gy + 1.0f);
    v->nx = gx * inv;
    v->ny = gy * inv;
    v->nz = -inv;
}

/* The vertex of block post (i, j) of level l (not in its hole). */
static inline void make_vertex(const ter_mesh *m, const lev *l, int i, int j, ter_vertex *v)
{
    const ter_grid *g = m->grid;
    const int last = l->k == m->p.levels - 1;
    long row = (long)(l->br + i) * l->s, col = (long)(l->bc + j) * l->s;
    long rr = clampl(row, 0, g->rows - 1), cc = clampl(col, 0, g->cols - 1);
    long pi = rr * g->cols + cc;
    const long s = l->s;
    float z0 = -g->elev[pi];
    float z1 = z0;
    grad_at(g, row, col, s, v->g0);
    v->g1[0] = v->g0[0];
    v->g1[1] = v->g0[1];
    if (!last) {
        int rodd = ((l->br + i) & 1) != 0, codd = ((l->bc + j) & 1) != 0;
        if (rodd && codd) {
            z1 = 0.5f * (zat(g, row - s, col - s) + zat(g, row + s, col + s));
            grad_mean(g, row - s, col - s, row + s, col + s, 2 * s, v->g1);
        } else if (rodd) {
            z1 = 0.5f * (zat(g, row - s, col) + zat(g, row + s, col));
            grad_mean(g, row - s, col, row + s, col, 2 * s, v->g1);
        } else if (codd) {
            z1 = 0.5f * (zat(g, row, col - s) + zat(g, row, col + s));
            grad_mean(g, row, col - s, row, col + s, 2 * s, v->g1);
        } else {
            grad_at(g, row, col, 2 * s, v->g1);
        }
    }
    float mo = morph_of(m, l->k, (int)row, (int)col);
    v->x = (float)(g->x0 + row * g->dy - m->origin_x);
    v->y = (float)(g->y0 + col * g->dx - m->origin_y);
    v->z0 = z0;
    v->z1 = z1;
    v->morph = mo;
    v->z = z0 + mo * (z1 - z0);
    vertex_normal(v);
    v->row = (int32_t)row;
    v->col = (int32_t)col;
    v->level = (uint16_t)l->k;
    v->flags = 0;
}

static void fill_level_verts(ter_mesh *m, int k)
{
    lev l = make_lev(m, k);
    ter_vertex *v = m->verts + l.vbase;
    for (int i = 0; i < l.n; i++)
        for (int j = 0; j < l.n; j++) {
            if (in_hole(&l, i, j)) {
                j = l.hj0 + l.r0 - 1;
                continue;
            }
            make_vertex(m, &l, i, j, v++);
        }
}

/* Incremental: level k's block or hole moved from placement (obr, obc) to
 * the mesh's current one. Posts that stay in the level keep their vertex
 * (moved to its new slot); only the posts the move exposed are made. Rows
 * go through a row buffer, in the order (ascending or descending) in which
 * no row's new slots overwrite an old row still to be read; when neither
 * order is safe (it never happens for moves of less than a block, but the
 * check is cheap) or the row is too long for the buffer, the level is
 * filled whole. Returns the number of vertices made. */
#define ROWBUF 1024
/* (sdr, sdc): a rebase's shift of the post indices still owed by this
 * level's vertices (0, 0 within a window), paid as the rows are copied. */
static void shift_posts(ter_vertex *v, int count, long sdr, long sdc)
{
    for (int q = 0; q < count; q++) {
        v[q].row -= (int32_t)sdr;
        v[q].col -= (int32_t)sdc;
    }
}

static long shift_level(ter_mesh *m, int k, const int obr[], const int obc[], long sdr, long sdc)
{
    lev nl = make_lev(m, k), ol = make_lev_at(m, k, obr, obc);
    const int n = nl.n, r0 = nl.r0;
    const int di = nl.br - ol.br, dj = nl.bc - ol.bc;
    if (n > ROWBUF || abs(di) >= n || abs(dj) >= n) {
        fill_level_verts(m, k);
        return 3L * r0 * r0;
    }
    int asc = 1, desc = 1;
    for (int i = 0; i < n; i++) {
        /* ascending: after new row i, old rows from o + 1 up are still to be
         * read; descending: old rows below o are */
        int o = i + di, up = o + 1 < 0 ? 0 : o + 1, dn = o > n ? n : o;
        if (up < n && row_base(&nl, i + 1) > row_base(&ol, up))
            asc = 0;
        if (dn > 0 && row_base(&nl, i) < row_base(&ol, dn))
            desc = 0;
    }
    if (!asc && !desc) {
        fill_level_verts(m, k);
        return 3L * r0 * r0;
    }
    ter_vertex buf[ROWBUF];
    long made = 0;
    /* only the hole moved: rows clear of both holes keep their slots */
    int rlo = 0, rhi = n - 1;
    if (di == 0 && dj == 0 && k > 0) {
        rlo = nl.hi0 < ol.hi0 ? nl.hi0 : ol.hi0;
        rhi = (nl.hi0 > ol.hi0 ? nl.hi0 : ol.hi0) + r0 - 1;
    }
    for (int q = 0; q < n; q++) {
        int i = asc ? q : n - 1 - q, o = i + di;
        if (i < rlo || i > rhi) { /* clear of both holes: the same slots */
            if (sdr || sdc)
                shift_posts(m->verts + row_base(&nl, i), n, sdr, sdc);
            continue;
        }
        int have = o >= 0 && o < n;
        if (have) { /* the old row into buf, by old column */
            const ter_vertex *src = m->verts + row_base(&ol, o);
            int in_h = k > 0 && o >= ol.hi0 && o < ol.hi0 + r0;
            if (in_h) {
                memcpy(buf, src, sizeof *buf * (size_t)ol.hj0);
                memcpy(buf + ol.hj0 + r0, src + ol.hj0, sizeof *buf * (size_t)(n - ol.hj0 - r0));
            } else {
                memcpy(buf, src, sizeof *buf * (size_t)n);
            }
        }
        ter_vertex *dst = m->verts + row_base(&nl, i);
        for (int j = 0; j < n; j++) {
            if (in_hole(&nl, i, j)) {
                j = nl.hj0 + r0 - 1;
                continue;
            }
            int oj = j + dj;
            if (have && oj >= 0 && oj < n && !in_hole(&ol, o, oj)) {
                *dst = buf[oj];
                dst->row -= (int32_t)sdr;
                dst->col -= (int32_t)sdc;
                dst++;
            } else {
                make_vertex(m, &nl, i, j, dst++);
                made++;
            }
        }
    }
    return made;
}

static inline void bound_post(ter_block *b, const ter_vertex *v)
{
    float z0 = v->z0, z1 = v->z1, lo = b->zmin, hi = b->zmax;
    lo = z0 < lo ? z0 : lo;
    lo = z1 < lo ? z1 : lo;
    hi = z0 > hi ? z0 : hi;
    hi = z1 > hi ? z1 : hi;
    b->zmin = lo;
    b->zmax = hi;
    if (v->row < b->rmin)
        b->rmin = v->row;
    if (v->row > b->rmax)
        b->rmax = v->row;
    if (v->col < b->cmin)
        b->cmin = v->col;
    if (v->col > b->cmax)
        b->cmax = v->col;
}

static void block_init(ter_block *b, uint32_t first)
{
    b->first_tri = first;
    b->tri_count = 0;
    b->rmin = b->cmin = INT32_MAX;
    b->rmax = b->cmax = INT32_MIN;
    b->zmin = INFINITY;
    b->zmax = -INFINITY;
}

static inline void emit(ter_mesh *m, uint32_t *t, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t *ix = m->index + 3 * (size_t)(*t);
    ix[0] = a;
    ix[1] = b;
    ix[2] = c;
    (*t)++;
}

/* Seam triangle with its winding fixed to counter-clockwise in (col, row). */
static inline void emit_ccw(ter_mesh *m, uint32_t *t, uint32_t a, uint32_t b, uint32_t c)
{
    const ter_vertex *A = m->verts + a, *B = m->verts + b, *C = m->verts + c;
    long area = (long)(B->col - A->col) * (C->row - A->row) - (long)(C->col - A->col) * (B->row - A->row);
    if (area < 0)
        emit(m, t, a, c, b);
    else
        emit(m, t, a, b, c);
}

/* Zip one trapezoid side: fine chain fi[0..nf-1], coarse chain ci[0..nc-1],
 * both ordered along the side; pos arrays give their coordinates. */
static void zip(ter_mesh *m, uint32_t *t, const uint32_t *fi, const long *fp, int nf,
                const uint32_t *ci, const long *cp, int nc)
{
    int a = 0, b = 0;
    while (a < nf - 1 || b < nc - 1) {
        int adv_fine;
        if (b == nc - 1)
            adv_fine = 1;
        else if (a == nf - 1)
            adv_fine = 0;
        else
            adv_fine = fp[a] + fp[a + 1] < cp[b] + cp[b + 1];
        if (adv_fine) {
            emit_ccw(m, t, fi[a], fi[a + 1], ci[b]);
            a++;
        } else {
            emit_ccw(m, t, fi[a], ci[b], ci[b + 1]);
            b++;
        }
    }
}

/* Bounds of one cell tile of level l: the four corners of each of its cells
 * (those not touching the hole). A tile clear of the hole covers a full
 * patch of posts, read row by row from their consecutive slots. */
static void bound_tile(const ter_mesh *m, const lev *l, ter_block *b, int i0, int i1, int j0,
                       int j1)
{
    const ter_vertex *V = m->verts;
    int touches = l->k > 0 && i1 >= l->hi0 && i0 < l->hi0 + l->r0 && j1 >= l->hj0 &&
                  j0 < l->hj0 + l->r0;
    if (!touches) {
        float zlo = b->zmin, zhi = b->zmax;
        for (int i = i0; i <= i1; i++) {
            const ter_vertex *v = V + vidx(l, i, j0);
            for (int j = j0; j <= j1; j++, v++) { /* branch-free min/max */
                float za = v->z0, zb = v->z1;
                zlo = za < zlo ? za : zlo;
                zlo = zb < zlo ? zb : zlo;
                zhi = za > zhi ? za : zhi;
                zhi = zb > zhi ? zb : zhi;
            }
        }
        const ter_vertex *a = V + vidx(l, i0, j0), *c = V + vidx(l, i1, j1);
        b->zmin = zlo;
        b->zmax = zhi;
        b->rmin = a->row;
        b->cmin = a->col;
        b->rmax = c->row;
        b->cmax = c->col;
        return;
    }
    for (int i = i0; i < i1; i++)
        for (int j = j0; j < j1; j++) {
            if (i + 1 >= l->hi0 && i < l->hi0 + l->r0 && j + 1 >= l->hj0 && j < l->hj0 + l->r0)
                continue;
            bound_post(b, V + vidx(l, i, j));
            bound_post(b, V + vidx(l, i, j + 1));
            bound_post(b, V + vidx(l, i + 1, j + 1));
            bound_post(b, V + vidx(l, i + 1, j));
        }
}

/* Level k's triangles and blocks. cells / seam: 0 leave them, 1 recompute
 * the blocks' bounds only (the vertices moved, the indices did not), 2 emit
 * the triangles too. The seam is the zipper between level k-1 and k. */
enum { TRI_KEEP = 0, TRI_BOUNDS = 1, TRI_EMIT = 2 };
/* Cells of tile rows ti0..ti1 only (the rest are kept as they are). */
static void fill_level_tris_rows(ter_mesh *m, int k, int cells, int seam, int ti0, int ti1)
{
    lev l = make_lev(m, k);
    uint32_t t;
    ter_block *blk = m->blocks + m->bbase[k];
    int tps = tiles_per_side(l.r0);
    const ter_vertex *V = m->verts;
    {
        uint32_t n = 2u * (uint32_t)l.r0, cc = (n - 1) * (n - 1);
        if (k > 0)
            cc -= (uint32_t)(l.r0 + 1) * (uint32_t)(l.r0 + 1);
        t = m->tbase[k] + 2 * cc; /* where the seam starts */
    }
    if (cells != TRI_KEEP) {
        ti0 = ti0 < 0 ? 0 : ti0;
        ti1 = ti1 > tps - 1 ? tps - 1 : ti1;
        /* tile rows before ti0 are unchanged, so the band starts where they end */
        uint32_t tc = ti0 == 0 ? m->tbase[k] : blk[ti0 * tps].first_tri;
        for (int ti = ti0; ti <= ti1; ti++)
            for (int tj = 0; tj < tps; tj++) {
                ter_block *b = blk + ti * tps + tj;
                int i1 = (ti + 1) * TILE < l.n - 1 ? (ti + 1) * TILE : l.n - 1;
                int j1 = (tj + 1) * TILE < l.n - 1 ? (tj + 1) * TILE : l.n - 1;
                if (cells == TRI_BOUNDS) {
                    uint32_t first = b->first_tri, cnt = b->tri_count;
                    block_init(b, first);
                    b->tri_count = cnt;
                    if (cnt)
                        bound_tile(m, &l, b, ti * TILE, i1, tj * TILE, j1);
                    continue;
                }
                uint32_t t0c = tc;
                block_init(b, tc);
                for (int i = ti * TILE; i < i1; i++)
                    for (int j = tj * TILE; j < j1; j++) {
                        if (k > 0 && i + 1 >= l.hi0 && i < l.hi0 + l.r0 && j + 1 >= l.hj0 &&
                            j < l.hj0 + l.r0)
                            continue;
                        uint32_t A = vidx(&l, i, j), B = vidx(&l, i, j + 1);
                        uint32_t C = vidx(&l, i + 1, j + 1), D = vidx(&l, i + 1, j);
                        emit(m, &tc, A, B, C);
                        emit(m, &tc, A, C, D);
                    }
                b->tri_count = tc - t0c;
                if (b->tri_count)
                    bound_tile(m, &l, b, ti * TILE, i1, tj * TILE, j1);
            }
    }
    blk += tps * tps;
    if (k == 0 || seam == TRI_KEEP)
        return;
    const int n = l.n, r0 = l.r0;
    const int nsb = seam_blocks(r0);
    if (seam == TRI_BOUNDS) {
        for (int q = 0; q < 4 * nsb; q++) {
            ter_block *b = blk++;
            uint32_t a = b->first_tri, e = a + b->tri_count;
            block_init(b, a);
            b->tri_count = e - a;
            for (uint32_t tt = a; tt < e; tt++)
                for (int c = 0; c < 3; c++)
                    bound_post(b, V + m->index[3 * (size_t)tt + c]);
        }
        return;
    }
    /* the seam with level k-1 */
    lev f = make_lev(m, k - 1);
    enum { MAXC = 4096 }; /* chain lengths: 2 r0 <= MAXC is checked at build */
    uint32_t fidx[MAXC], cidx[MAXC];
    long fpos[MAXC], cpos[MAXC];
    for (int side = 0; side < 4; side++) {
        uint32_t t_side = t;
        int nf = n, nc = r0 + 2;
        for (int u = 0; u < nf; u++) {
            int i, j;
            switch (side) {
            case 0: i = 0; j = u; break;            /* south */
            case 1: i = n - 1; j = u; break;        /* north */
            case 2: i = u; j = 0; break;            /* west */
            default: i = u; j = n - 1; break;       /* east */
            }
            fidx[u] = vidx(&f, i, j);
            fpos[u] = side < 2 ? V[fidx[u]].col : V[fidx[u]].row;
        }
        for (int u = 0; u < nc; u++) {
            int i, j;
            switch (side) {
            case 0: i = l.hi0 - 1; j = l.hj0 - 1 + u; break;
            case 1: i = l.hi0 + r0; j = l.hj0 - 1 + u; break;
            case 2: i = l.hi0 - 1 + u; j = l.hj0 - 1; break;
            default: i = l.hi0 - 1 + u; j = l.hj0 + r0; break;
            }
            cidx[u] = vidx(&l, i, j);
            cpos[u] = side < 2 ? V[cidx[u]].col : V[cidx[u]].row;
        }
        zip(m, &t, fidx, fpos, nf, cidx, cpos, nc);
        /* cut the side's triangles into blocks of ZCH */
        for (int q = 0; q < nsb; q++) {
            ter_block *b = blk++;
            uint32_t a = t_side + (uint32_t)(q * ZCH), e = a + ZCH < t ? a + ZCH : t;
            block_init(b, a);
            for (uint32_t tt = a; tt < e; tt++)
                for (int c = 0; c < 3; c++)
                    bound_post(b, V + m->index[3 * (size_t)tt + c]);
            b->tri_count = e > a ? e - a : 0;
        }
    }
}

static void fill_level_tris_sel(ter_mesh *m, int k, int cells, int seam)
{
    fill_level_tris_rows(m, k, cells, seam, 0, 1 << 30);
}

static void fill_level_tris(ter_mesh *m, int k) { fill_level_tris_sel(m, k, TRI_EMIT, TRI_EMIT); }

/* Clipped meshes: drop triangles touching posts outside the grid and the
 * vertices no triangle uses; fix the block ranges and remap the indices. */
static void compact_clipped(ter_mesh *m)
{
    const ter_grid *g = m->grid;
    size_t nv = m->vbase[m->p.levels];
    for (size_t i = 0; i < nv; i++) {
        ter_vertex *v = m->verts + i;
        v->flags = (v->row < 0 || v->row >= g->rows || v->col < 0 || v->col >= g->cols) ? 0x8000 : 0;
    }
    size_t nt = 0, nb = m->bbase[m->p.levels];
    for (size_t bi = 0; bi < nb; bi++) {
        ter_block *b = m->blocks + bi;
        uint32_t first = (uint32_t)nt;
        for (uint32_t t = b->first_tri; t < b->first_tri + b->tri_count; t++) {
            uint32_t *ix = m->index + 3 * (size_t)t;
            if ((m->verts[ix[0]].flags | m->verts[ix[1]].flags | m->verts[ix[2]].flags) & 0x8000)
                continue;
            uint32_t *o = m->index + 3 * nt;
            o[0] = ix[0];
            o[1] = ix[1];
            o[2] = ix[2];
            for (int q = 0; q < 3; q++)
                m->verts[ix[q]].flags |= 0x4000;
            nt++;
        }
        b->first_tri = first;
        b->tri_count = (uint32_t)nt - first;
    }
    /* new index of each kept vertex, kept in its (float) morph slot as bits */
    uint32_t w = 0;
    for (size_t i = 0; i < nv; i++) {
        if (m->verts[i].flags & 0x4000) {
            memcpy(&m->verts[i].morph, &w, sizeof w);
            w++;
        }
    }
    for (size_t t = 0; t < 3 * nt; t++) {
        uint32_t ni;
        memcpy(&ni, &m->verts[m->index[t]].morph, sizeof ni);
        m->index[t] = ni;
    }
    w = 0;
    for (size_t i = 0; i < nv; i++) {
        if (m->verts[i].flags & 0x4000) {
            ter_vertex v = m->verts[i];
            v.flags = 0;
            v.morph = morph_of(m, v.level, v.row, v.col);
            v.z = v.z0 + v.morph * (v.z1 - v.z0);
            vertex_normal(&v);
            m->verts[w++] = v;
        }
    }
    m->vert_count = w;
    m->tri_count = nt;
}

static void place_all(const ter_grid *g, const ter_vtra_params *p, int r0, double x, double y,
                      int br[], int bc[], double *pr, double *pc, int *clipped)
{
    double fr = (x - g->x0) / g->dy, fc = (y - g->y0) / g->dx;
    int a = place_axis(g->rows, fr, r0, p->levels, p->max_res, br, pr);
    int b = place_axis(g->cols, fc, r0, p->levels, p->max_res, bc, pc);
    *clipped = a || b;
}

ter_status ter_vtra_build(const ter_grid *g, const ter_vtra_params *p, double x, double y,
                          ter_mesh *m)
{
    int r0;
    if (check_params(p, &r0) != TER_OK || !g || !g->elev || !(x == x) || !(y == y))
        return TER_ERR_ARG;
    size_t nv, nt, nb;
    ter_vtra_capacity(p, &nv, &nt, &nb);
    if (m->vert_cap < nv || m->tri_cap < nt || m->block_cap < nb || !m->verts || !m->index ||
        !m->blocks)
        return TER_ERR_CAPACITY;
    if (2 * r0 + 2 > 4096)
        return TER_ERR_ARG;
    m->p = *p;
    m->r0 = r0;
    m->grid = g;
    layout(r0, p->levels, m->vbase, m->tbase, m->bbase);
    int clipped;
    place_all(g, p, r0, x, y, m->br, m->bc, &m->pr, &m->pc, &clipped);
    m->clipped = clipped != 0;
    /* origin: the outer block's centre post, in world metres */
    long S = (long)p->max_res << (p->levels - 1);
    m->origin_x = g->x0 + (double)(m->br[p->levels - 1] + r0) * S * g->dy;
    m->origin_y = g->y0 + (double)(m->bc[p->levels - 1] + r0) * S * g->dx;
    for (int k = 0; k < p->levels; k++)
        fill_level_verts(m, k);
    for (int k = 0; k < p->levels; k++)
        fill_level_tris(m, k);
    m->vert_count = nv;
    m->tri_count = nt;
    m->block_count = nb;
    if (m->clipped)
        compact_clipped(m);
    return TER_OK;
}

/* Re-blend level k's morph after the observer moved from (opr, opc). The
 * morph is exactly 0 wherever the Chebyshev distance in level steps is at
 * most a0 = r0 - 1.5 - w; posts that close (with a post to spare) to both
 * the old and the new observer kept their 0 (copied or made with it), so
 * each row skips its central run of them, and the hole. */
static void blend_run(ter_vertex *v, int count, double dr, double col0, double s, double pc,
                      const morph_k *c)
{
    for (int q = 0; q < count; q++, v++) {
        float mo = morph_t(c, dr, fabs(col0 + q * s - pc));
        v->morph = mo;
        v->z = v->z0 + mo * (v->z1 - v->z0);
        vertex_normal(v);
    }
}

static void reblend_level(ter_mesh *m, int k, double opr, double opc)
{
    lev l = make_lev(m, k);
    const morph_k mc = morph_consts(m, k);
    const double s = (double)l.s, a0 = mc.a0 * s - 1.0; /* posts, one to spare */
    const double pr = m->pr, pc = m->pc;
    /* block columns of the central run: |col - pc| <= a0 and |col - opc| <= a0 */
    const double clo = fmax(pc, opc) - a0, chi = fmin(pc, opc) + a0;
    const int jlo = (int)ceil(clo / s) - l.bc, jhi = (int)floor(chi / s) - l.bc;
    for (int i = 0; i < l.n; i++) {
        ter_vertex *v0 = m->verts + row_base(&l, i);
        int hrow = k > 0 && i >= l.hi0 && i < l.hi0 + l.r0;
        double row = (double)(l.br + i) * s, dr = fabs(row - pr);
        int inner = a0 > 0 && dr <= a0 && fabs(row - opr) <= a0 && jlo <= jhi;
        int j = 0;
        while (j < l.n) {
            if (hrow && j >= l.hj0 && j < l.hj0 + l.r0) {
                j = l.hj0 + l.r0;
                continue;
            }
            if (inner && j >= jlo && j <= jhi) {
                j = jhi + 1;
                continue;
            }
            int end = l.n;
            if (hrow && l.hj0 > j && l.hj0 < end)
                end = l.hj0;
            if (inner && jlo > j && jlo < end)
                end = jlo;
            int slot = hrow && j >= l.hj0 + l.r0 ? j - l.r0 : j;
            blend_run(v0 + slot, end - j, dr, (double)(l.bc + j) * s, s, pc, &mc);
            j = end;
        }
    }
}

/* The update; (sdr, sdc) nonzero: the vertices still hold the post indices
 * of the grid before a rebase (everything else is already on the new grid),
 * and are shifted by them as the update passes over each level. */
static ter_status update_shifted(ter_mesh *m, double x, double y, int *levels_rebuilt, long sdr,
                                 long sdc)
{
    const ter_grid *g = m->grid;
    const int L = m->p.levels;
    if (levels_rebuilt)
        *levels_rebuilt = 0;
    if (!g || !(x == x) || !(y == y))
        return TER_ERR_ARG;
    int br[TER_MAX_LEVELS], bc[TER_MAX_LEVELS], clipped;
    double pr, pc;
    place_all(g, &m->p, m->r0, x, y, br, bc, &pr, &pc, &clipped);
    long S = (long)m->p.max_res << (L - 1);
    double far_r = fabs(g->x0 + pr * g->dy - m->origin_x) / g->dy;
    double far_c = fabs(g->y0 + pc * g->dx - m->origin_y) / g->dx;
    if (clipped || m->clipped || far_r > 4.0 * S * m->r0 || far_c > 4.0 * S * m->r0) {
        ter_vtra_params p = m->p;
        if (levels_rebuilt)
            *levels_rebuilt = L;
        return ter_vtra_build(g, &p, x, y, m);
    }
    /* What the move changes, level by level:
     *   - vertices of level k: when its block moved or its hole moved (the
     *     hole is where level k-1 sits); only the exposed posts are made;
     *   - cell triangles of level k: only when its hole moved relative to
     *     its block (the slots are row-major around the hole), never for
     *     the core; otherwise only the blocks' bounds are redone;
     *   - the seam between k-1 and k: when their relative placement changed
     *     (it decides the zipper); otherwise its bounds, if either side's
     *     vertices changed. */
    int obr[TER_MAX_LEVELS], obc[TER_MAX_LEVELS];
    memcpy(obr, m->br, sizeof obr);
    memcpy(obc, m->bc, sizeof obc);
    int vch[TER_MAX_LEVELS], hch[TER_MAX_LEVELS], rel[TER_MAX_LEVELS];
    for (int k = 0; k < L; k++) {
        int moved = br[k] != obr[k] || bc[k] != obc[k];
        hch[k] = k > 0 && (hole_lo(br, k) != hole_lo(obr, k) || hole_lo(bc, k) != hole_lo(obc, k));
        vch[k] = moved || hch[k];
        rel[k] = k > 0 && (br[k - 1] - 2 * br[k] != obr[k - 1] - 2 * obr[k] ||
                           bc[k - 1] - 2 * bc[k] != obc[k - 1] - 2 * obc[k] ||
                           (k > 1 && (hch[k - 1])));
    }
    int pmoved = pr != m->pr || pc != m->pc;
    const double opr = m->pr, opc = m->pc;
    memcpy(m->br, br, sizeof br);
    memcpy(m->bc, bc, sizeof bc);
    m->pr = pr;
    m->pc = pc;
    int n = 0;
    for (int k = 0; k < L; k++)
        if (vch[k]) {
            shift_level(m, k, obr, obc, sdr, sdc);
            n++;
        } else if (sdr || sdc) {
            shift_posts(m->verts + m->vbase[k], (int)(m->vbase[k + 1] - m->vbase[k]), sdr, sdc);
        }
    /* morph: the observer moved, so every band is re-blended (the shifted
     * vertices carry their old factor) */
    if (m->p.morph && (pmoved || n))
        for (int k = 0; k < L - 1; k++)
            reblend_level(m, k, opr, opc);
    for (int k = 0; k < L; k++) {
        int cells = hch[k] ? TRI_EMIT : (vch[k] ? TRI_BOUNDS : TRI_KEEP);
        int seam = k == 0 ? TRI_KEEP
                          : (rel[k] || hch[k] ? TRI_EMIT
                                              : (vch[k] || vch[k - 1] ? TRI_BOUNDS : TRI_KEEP));
        int ti0 = 0, ti1 = 1 << 30;
        if (hch[k] && br[k] == obr[k] && bc[k] == obc[k]) {
            /* only the hole moved: the cells that change (and the tiles whose
             * triangle count does) are in the rows next to either hole; the
             * prefix before them and, the hole's cell count being fixed, the
             * tiles after them keep their triangles and their bounds */
            int h0 = hole_lo(br, k), h1 = hole_lo(obr, k);
            int lo = (h0 < h1 ? h0 : h1) - 1, hi = (h0 > h1 ? h0 : h1) + m->r0 - 1;
            ti0 = lo / TILE;
            ti1 = hi / TILE;
        }
        if (cells != TRI_KEEP || seam != TRI_KEEP)
            fill_level_tris_rows(m, k, cells, seam, ti0, ti1);
    }
    if (levels_rebuilt)
        *levels_rebuilt = n;
    return TER_OK;
}

ter_status ter_vtra_update(ter_mesh *m, double x, double y, int *levels_rebuilt)
{
    return update_shifted(m, x, y, levels_rebuilt, 0, 0);
}

/* Rebase: the mesh moves onto grid g2, whose post (r, c) holds the data of
 * post (r + dr, c + dc) of the mesh's grid (a pager's next window). With dr
 * and dc multiples of the coarsest step every block, hole and seam keeps
 * its shape, so the vertices and triangles stay; only the post indices
 * shift. A vertex whose stencil (its coarse target and gradients reach 3
 * steps) left either grid was clamped in one and not the other, and is
 * made again from g2; blocks of such levels get their bounds again. Then
 * the ordinary incremental update follows the observer. */
static int stencil_inside(long v, long reach, long lo, long hi)
{
    return v - reach >= lo && v + reach <= hi;
}

ter_status ter_vtra_rebase(ter_mesh *m, const ter_grid *g2, long dr, long dc, double x,
                           double y, int *levels_rebuilt)
{
    const ter_grid *g1 = m->grid;
    const int L = m->p.levels;
    const long S = (long)m->p.max_res << (L - 1);
    if (!g1 || !g2 || !g2->elev)
        return TER_ERR_ARG;
    if (m->clipped || dr % S != 0 || dc % S != 0 || g1->dx != g2->dx || g1->dy != g2->dy) {
        ter_vtra_params p = m->p;
        if (levels_rebuilt)
            *levels_rebuilt = L;
        return ter_vtra_build(g2, &p, x, y, m);
    }
    for (int k = 0; k < L; k++) {
        const long s = (long)m->p.max_res << k;
        m->br[k] -= (int)(dr / s);
        m->bc[k] -= (int)(dc / s);
    }
    m->pr -= (double)dr;
    m->pc -= (double)dc;
    m->grid = g2;
    /* the rows and columns both grids hold, in g2's indices */
    const long rlo = -dr > 0 ? -dr : 0, clo = -dc > 0 ? -dc : 0;
    const long rhi = (g1->rows - 1 - dr) < (g2->rows - 1) ? g1->rows - 1 - dr : g2->rows - 1;
    const long chi = (g1->cols - 1 - dc) < (g2->cols - 1) ? g1->cols - 1 - dc : g2->cols - 1;
    /* G9: where every level's block, with its stencils' reach, lies inside
     * both grids (the mesh far from the windows' edges, as with the worlds'
     * 513-post cells), no vertex is made again and the shift of the post
     * indices is left to the update, which pays it as it copies the levels
     * that move (one pass over the vertices fewer on the swap frame). */
    int edge = 0;
    for (int k = 0; k < L; k++) {
        const long s = (long)m->p.max_res << k, reach = 3L * s, span = (2L * m->r0 - 1) * s;
        const long r = (long)m->br[k] * s, c = (long)m->bc[k] * s;
        edge |= !(stencil_inside(r, reach, rlo, rhi) && stencil_inside(r + span, reach, rlo, rhi) &&
                  stencil_inside(c, reach, clo, chi) && stencil_inside(c + span, reach, clo, chi));
    }
    int remade[TER_MAX_LEVELS] = {0};
    for (int k = 0; k < L && edge; k++) {
        lev l = make_lev(m, k);
        const long reach = 3L * l.s;
        ter_vertex *v = m->verts + m->vbase[k], *end = m->verts + m->vbase[k + 1];
        for (; v < end; v++) {
            v->row -= (int32_t)dr;
            v->col -= (int32_t)dc;
            if (stencil_inside(v->row, reach, rlo, rhi) &&
                stencil_inside(v->col, reach, clo, chi))
                continue;
            const int i = v->row / l.s - l.br, j = v->col / l.s - l.bc;
            const float vx = v->x, vy = v->y;
            make_vertex(m, &l, i, j, v);
            v->x = vx; /* the same world point: keep it relative to the same origin */
            v->y = vy;
            remade[k] = 1;
        }
    }
    /* Blocks: shifted; those with a remade vertex (their posts within the
     * reach of an edge) bounded again from their triangles, as the seams
     * are; the same min and max as a build's. */
    for (int k = 0; k < L; k++) {
        const long reach = 3L * ((long)m->p.max_res << k);
        for (uint32_t b = m->bbase[k]; b < m->bbase[k + 1]; b++) {
            ter_block *bl = m->blocks + b;
            if (!bl->tri_count)
                continue;
            bl->rmin -= (int32_t)dr;
            bl->rmax -= (int32_t)dr;
            bl->cmin -= (int32_t)dc;
            bl->cmax -= (int32_t)dc;
            if (!(remade[k] || (k > 0 && remade[k - 1])) ||
                (bl->rmin - reach >= rlo && bl->rmax + reach <= rhi && bl->cmin - reach >= clo &&
                 bl->cmax + reach <= chi))
                continue;
            const uint32_t a = bl->first_tri, e = a + bl->tri_count;
            block_init(bl, a);
            bl->tri_count = e - a;
            for (uint32_t t = a; t < e; t++)
                for (int c = 0; c < 3; c++)
                    bound_post(bl, m->verts + m->index[3 * (size_t)t + c]);
        }
    }
    return edge ? ter_vtra_update(m, x, y, levels_rebuilt)
                : update_shifted(m, x, y, levels_rebuilt, dr, dc);
}

int ter_vtra_swap_now(const ter_mesh *m, double x, double y, int held, int loader_busy)
{
    const ter_grid *g = m ? m->grid : NULL;
    if (!g || m->clipped || held >= TER_SWAP_HOLD || !(x == x) || !(y == y))
        return 1;
    const int L = m->p.levels;
    int br[TER_MAX_LEVELS], bc[TER_MAX_LEVELS], clipped;
    double pr, pc;
    place_all(g, &m->p, m->r0, x, y, br, bc, &pr, &pc, &clipped);
    if (clipped)
        return 1;
    /* the old window must still hold every level, a coarsest step to spare */
    const long S = (long)m->p.max_res << (L - 1);
    int moving = 0;
    for (int k = 0; k < L; k++) {
        const long s = (long)m->p.max_res << k, span = (2L * m->r0 - 1) * s;
        const long r = (long)br[k] * s, c = (long)bc[k] * s;
        if (r < S || c < S || r + span > g->rows - 1 - S || c + span > g->cols - 1 - S)
            return 1;
        int hole = k > 0 && (hole_lo(br, k) != hole_lo(m->br, k) ||
                             hole_lo(bc, k) != hole_lo(m->bc, k));
        moving += br[k] != m->br[k] || bc[k] != m->bc[k] || hole;
    }
    return !loader_busy && 2 * moving <= L;
}

/* ---------------------------------------------------------------- culling */

static double wrap_pi(double a)
{
    while (a > TER_PI)
        a -= 2 * TER_PI;
    while (a < -TER_PI)
        a += 2 * TER_PI;
    return a;
}

/* Box bounding the view wedge [heading - fov/2, heading + fov/2] within the
 * horizon square of half-width H around (pr, pc). For fov <= 90 deg this is
 * exactly the thesis's Fig 3.4 row/column limits (the sector's own side is
 * cut at the observer's row or column, the other two at H tan(az)). */
static void sector_box(double pr, double pc, double H, double heading, double fov, double box[4])
{
    double r[8], c[8];
    int n = 0;
    r[n] = pr;
    c[n] = pc;
    n++;
    double az[2] = {heading - 0.5 * fov, heading + 0.5 * fov};
    for (int e = 0; e < 2; e++) {
        double cn = cos(az[e]), se = sin(az[e]);
        double t = H / fmax(fabs(cn), fabs(se));
        r[n] = pr + t * cn;
        c[n] = pc + t * se;
        n++;
    }
    static const double corner_az[4] = {TER_PI / 4, 3 * TER_PI / 4, -3 * TER_PI / 4, -TER_PI / 4};
    for (int q = 0; q < 4; q++) {
        double rel = wrap_pi(corner_az[q] - heading);
        if (fabs(rel) <= 0.5 * fov) {
            r[n] = pr + H * (q < 2 ? (q == 0 ? 1 : -1) : (q == 2 ? -1 : 1));
            c[n] = pc + H * (q < 2 ? 1 : -1);
            n++;
        }
    }
    box[0] = box[1] = r[0];
    box[2] = box[3] = c[0];
    for (int i = 1; i < n; i++) {
        box[0] = fmin(box[0], r[i]);
        box[1] = fmax(box[1], r[i]);
        box[2] = fmin(box[2], c[i]);
        box[3] = fmax(box[3], c[i]);
    }
}

typedef struct plane {
    double n[3], d;
} plane;

static int make_planes(const ter_frustum *f, plane pl[5])
{
    double cp = cos(f->pitch), sp = sin(f->pitch), ch = cos(f->heading), sh = sin(f->heading);
    double F[3] = {cp * ch, cp * sh, -sp}, R[3] = {-sh, ch, 0};
    double D[3] = {F[1] * R[2] - F[2] * R[1], F[2] * R[0] - F[0] * R[2], F[0] * R[1] - F[1] * R[0]};
    double a = 0.5 * f->hfov, b = 0.5 * f->vfov;
    for (int i = 0; i < 3; i++) {
        pl[0].n[i] = cos(a) * R[i] + sin(a) * F[i];
        pl[1].n[i] = -cos(a) * R[i] + sin(a) * F[i];
        pl[2].n[i] = cos(b) * D[i] + sin(b) * F[i];
        pl[3].n[i] = -cos(b) * D[i] + sin(b) * F[i];
        pl[4].n[i] = -F[i];
    }
    for (int k = 0; k < 4; k++)
        pl[k].d = 0;
    pl[4].d = f->far_dist > 0 ? f->far_dist : 1e30;
    return 5;
}

/* Is the box [lo, hi] (camera-relative) entirely outside one plane? */
static int box_outside(const plane *pl, int np, const double lo[3], const double hi[3])
{
    for (int k = 0; k < np; k++) {
        double s = pl[k].d;
        for (int i = 0; i < 3; i++)
            s += pl[k].n[i] * (pl[k].n[i] >= 0 ? hi[i] : lo[i]);
        if (s < 0)
            return 1;
    }
    return 0;
}

size_t ter_cull(ter_mesh *m, bool sector, double heading, double fov, const ter_frustum *fr,
                uint32_t *out, size_t out_cap, ter_cull_stats *st)
{
    ter_cull_stats s;
    memset(&s, 0, sizeof s);
    const ter_grid *g = m->grid;
    for (size_t i = 0; i < m->vert_count; i++)
        m->verts[i].flags = 0;
    s.tris_in = m->tri_count;
    s.verts_in = m->vert_count;
    double H = m->p.horizon;
    double hd = wrap_pi(heading);
    s.sector = (int)floor(wrap_pi(hd + TER_PI / 4) / (TER_PI / 2) + 4) % 4;
    double box[4] = {-1e30, 1e30, -1e30, 1e30};
    if (sector && fov < 2 * TER_PI)
        sector_box(m->pr, m->pc, H, hd, fov, box);
    s.rmin = box[0];
    s.rmax = box[1];
    s.cmin = box[2];
    s.cmax = box[3];
    plane pl[5];
    int np = fr ? make_planes(fr, pl) : 0;
    size_t kept = 0;
    for (size_t bi = 0; bi < m->block_count; bi++) {
        const ter_block *b = m->blocks + bi;
        if (b->tri_count == 0)
            continue;
        int vis = 1;
        if (b->rmax < box[0] || b->rmin > box[1] || b->cmax < box[2] || b->cmin > box[3])
            continue; /* no triangle of it can pass the sector box */
        if (np) {
            double lo[3] = {g->x0 + b->rmin * g->dy - fr->x, g->y0 + b->cmin * g->dx - fr->y,
                            b->zmin - fr->z};
            double hi[3] = {g->x0 + b->rmax * g->dy - fr->x, g->y0 + b->cmax * g->dx - fr->y,
                            b->zmax - fr->z};
            vis = !box_outside(pl, np, lo, hi);
        }
        for (uint32_t t = b->first_tri; t < b->first_tri + b->tri_count; t++) {
            const uint32_t *ix = m->index + 3 * (size_t)t;
            ter_vertex *A = m->verts + ix[0], *B = m->verts + ix[1], *C = m->verts + ix[2];
            int rmin = A->row, rmax = A->row, cmin = A->col, cmax = A->col;
            rmin = B->row < rmin ? B->row : rmin;
            rmin = C->row < rmin ? C->row : rmin;
            rmax = B->row > rmax ? B->row : rmax;
            rmax = C->row > rmax ? C->row : rmax;
            cmin = B->col < cmin ? B->col : cmin;
            cmin = C->col < cmin ? C->col : cmin;
            cmax = B->col > cmax ? B->col : cmax;
            cmax = C->col > cmax ? C->col : cmax;
            if (rmax < box[0] || rmin > box[1] || cmax < box[2] || cmin > box[3])
                continue;
            A->flags |= TER_VERT_SECTOR;
            B->flags |= TER_VERT_SECTOR;
            C->flags |= TER_VERT_SECTOR;
            if (!vis || kept >= out_cap)
                continue;
            A->flags |= TER_VERT_VISIBLE;
            B->flags |= TER_VERT_VISIBLE;
            C->flags |= TER_VERT_VISIBLE;
            if (out) {
                out[3 * kept] = ix[0];
                out[3 * kept + 1] = ix[1];
                out[3 * kept + 2] = ix[2];
            }
            kept++;
        }
    }
    size_t nsec = 0, nvis = 0;
    for (size_t i = 0; i < m->vert_count; i++) {
        nsec += (m->verts[i].flags & TER_VERT_SECTOR) != 0;
        nvis += (m->verts[i].flags & TER_VERT_VISIBLE) != 0;
    }
    s.tris_out = kept;
    s.verts_out = nvis;
    s.verts_removed_sector = s.verts_in - nsec;
    s.verts_removed_frustum = nsec - nvis;
    if (st)
        *st = s;
    return kept;
}
