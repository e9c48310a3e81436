/* SPDX-License-Identifier: MIT
 * The pager as the dynamics and the terrain thread use it (issue 17):
 * flights across a 4 x 4 mosaic cut from one grid in every direction and
 * diagonally, with the floor read from the cells (on this thread and on a
 * second one, as the dynamics does) equal to the source grid's bit for bit
 * everywhere, seams included; the mesh rebased across every window swap
 * equal to a full build; corrupt and missing cells read as a flat floor
 * with an error; the resident cells within the budget. Under TSan
 * (ctest label "threads") the second reader checks the RCU-style reads. */
#include "harness.h"
#include "harness_sim.h"
#include "ter.h"
#include "wld.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { PG_N = 65, PG_CELLS = 4, PG_POSTS = PG_CELLS * (PG_N - 1) + 1 };
#define PG_SP 50.0

/* A rough floor with features at every scale (deterministic). */
static int pg_source(ter_grid *g)
{
    if (ter_grid_create(g, PG_POSTS, PG_POSTS, PG_SP, PG_SP) != TER_OK)
        return 1;
    for (int r = 0; r < PG_POSTS; r++)
        for (int c = 0; c < PG_POSTS; c++) {
            unsigned h = ((unsigned)r * 73856093u) ^ ((unsigned)c * 19349663u);
            h = (h ^ (h >> 13)) * 0x5bd1e995u;
            g->elev[(long)r * PG_POSTS + c] =
                (float)(-300.0 + 80.0 * sin(r * 0.05) * cos(c * 0.037) + 20.0 * sin(r * 0.31 + c * 0.2) +
                        (double)(h % 1000u) * 0.004);
        }
    ter_grid_finish(g, false);
    return 0;
}

/* The loader: a copy of the source's posts, normals and flags (as the
 * built-in bay is served), failing for the cells listed. */
typedef struct pg_src {
    const ter_grid *g;
    int fail_ci, fail_cj;  /* returns an error */
    int short_ci, short_cj; /* returns a cell of the wrong size */
    atomic_int loads;
} pg_src;

static int pg_load(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    pg_src *s = user;
    atomic_fetch_add(&s->loads, 1);
    if (ci == s->fail_ci && cj == s->fail_cj) {
        snprintf(err->msg, sizeof err->msg, "cell_%d_%d.tif: not a raster", ci, cj);
        return 1;
    }
    int n = ci == s->short_ci && cj == s->short_cj ? PG_N - 1 : PG_N;
    if (ter_grid_create(out, n, n, PG_SP, PG_SP) != TER_OK)
        return 1;
    for (int r = 0; r < n; r++) {
        long i = (long)(ci * (PG_N - 1) + r) * PG_POSTS + cj * (PG_N - 1);
        memcpy(out->elev + (long)r * n, s->g->elev + i, sizeof(float) * (size_t)n);
        memcpy(out->nrm + 2L * r * n, s->g->nrm + 2 * i, sizeof(int16_t) * 2 * (size_t)n);
        memcpy(out->flags + (long)r * n, s->g->flags + i, (size_t)n);
    }
    out->emin = s->g->emin;
    out->emax = s->g->emax;
    return 0;
}

static ter_pager *pg_create(pg_src *s, int max_cells)
{
    ter_pager_desc d = {PG_N,     PG_CELLS, PG_CELLS, PG_SP, PG_SP,    s->g->x0, s->g->y0,
                        pg_load,  s,        max_cells, 250.0, 32 * PG_SP, 0, 0}; /* whole cells */
    ter_error e;
    return ter_pager_create(&d, &e);
}

/* The floor from the cells equals the grid's at (x, y), depth and normal. */
static int pg_same_floor(ter_pager *p, const ter_grid *g, double x, double y)
{
    float a[3], b[3];
    double da = ter_pager_depth_normal(p, x, y, a), db = ter_depth_normal(g, x, y, b);
    ENSURE(da == db);
    ENSURE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
    return 0;
}

/* The second reader: the dynamics thread's floor queries around a moving
 * point that the flight publishes. */
typedef struct pg_reader {
    ter_pager *p;
    const ter_grid *g;
    _Atomic double x, y;
    atomic_int stop, bad, reads;
} pg_reader;

static void *pg_read_main(void *arg)
{
    pg_reader *r = arg;
    unsigned k = 1;
    while (!atomic_load(&r->stop)) {
        k = k * 1103515245u + 12345u;
        double x = atomic_load(&r->x) + ((double)(k >> 16 & 1023) - 512) * 0.7;
        double y = atomic_load(&r->y) + ((double)(k >> 6 & 1023) - 512) * 0.7;
        float a[3], b[3];
        double da = ter_pager_depth_normal(r->p, x, y, a), db = ter_depth_normal(r->g, x, y, b);
        if (da != db || a[0] != b[0] || a[1] != b[1] || a[2] != b[2])
            atomic_fetch_add(&r->bad, 1);
        atomic_fetch_add(&r->reads, 1);
    }
    return NULL;
}

/* How a flight takes a finished window (G9): at once (ter_pager_update),
 * on the frame ter_vtra_swap_now picks with the loader's real state (the
 * engine's way), or held as long as the old window holds the mesh (the
 * loader always called busy and nothing counted: the hold ends only when
 * the observer is about to leave the old window's coverage). */
enum { PG_SWAP_AT_ONCE, PG_SWAP_LIGHT, PG_SWAP_LAST };

/* Wait for the loader without swapping a finished window in. */
static void pg_wait_loader(ter_pager *p)
{
    int busy = 1;
    while (!ter_pager_next_ready(p, &busy) && busy) {
        struct timespec ts = {0, 200000};
        nanosleep(&ts, NULL);
    }
}

/* One flight from (fx0, fy0) to (fx1, fy1) in cell units of the mosaic,
 * with the mesh vp0, the swaps taken the way `how` says. */
static int pg_fly(const ter_grid *src, const ter_vtra_params *vp0, double fx0, double fy0,
                  double fx1, double fy1, int how)
{
    pg_src s = {src, -1, -1, -1, -1, 0};
    ter_pager *p = pg_create(&s, 18);
    ENSURE(p);
    pg_reader rd = {p, src, 0, 0, 0, 0, 0};
    const double cw = (PG_N - 1) * PG_SP;
    atomic_store(&rd.x, src->x0 + fx0 * cw);
    atomic_store(&rd.y, src->y0 + fy0 * cw);
    pthread_t th;
    ENSURE(pthread_create(&th, NULL, pg_read_main, &rd) == 0);
    const ter_vtra_params vp = *vp0;
    ter_mesh m, full;
    ENSURE(test_mesh_alloc(&m, &vp) == 0 && test_mesh_alloc(&full, &vp) == 0);
    const ter_grid *w = NULL;
    double wx0 = 0, wy0 = 0;
    unsigned gen = 0;
    int swaps = 0, rebased = 0, bad = 0, held = 0, holds = 0;
    const int steps = 120;
    for (int i = 0; i <= steps && !bad; i++) {
        double t = (double)i / steps;
        double x = src->x0 + (fx0 + t * (fx1 - fx0)) * cw, y = src->y0 + (fy0 + t * (fy1 - fy0)) * cw;
        atomic_store(&rd.x, x);
        atomic_store(&rd.y, y);
        int waiting = 0;
        if (how == PG_SWAP_AT_ONCE) {
            ter_pager_update(p, x, y, 3.0);
            if (i % 10 == 0)
                ter_pager_wait(p); /* now and then; the reads never depend on it */
        } else {
            ter_pager_update_held(p, x, y, 3.0);
            /* held to the last: every window as soon as the pager can make
             * it, so that which swaps wait does not depend on the loader's
             * speed (a sanitizer build's is a tenth) */
            if (i % 10 == 0 || how == PG_SWAP_LAST)
                pg_wait_loader(p);
            int busy = 0;
            if (ter_pager_next_ready(p, &busy)) {
                const ter_mesh *mm = w ? &m : NULL;
                if (how == PG_SWAP_LAST ? ter_vtra_swap_now(mm, x, y, 0, 1)
                                        : ter_vtra_swap_now(mm, x, y, held, busy)) {
                    ter_pager_take(p);
                    held = 0;
                } else {
                    held++;
                    holds++;
                    waiting = 1;
                }
            }
        }
        /* the floor under and around the vehicle, seams included */
        for (int q = -2; q <= 2; q++) {
            bad |= pg_same_floor(p, src, x + q * 0.37 * PG_SP, y - q * 0.61 * PG_SP);
            double sx = src->x0 + round((x - src->x0) / cw) * cw; /* the nearest seams */
            double sy = src->y0 + round((y - src->y0) / cw) * cw;
            bad |= pg_same_floor(p, src, sx, y + q * 3.1);
            bad |= pg_same_floor(p, src, x + q * 3.3, sy);
            bad |= pg_same_floor(p, src, sx, sy);
        }
        unsigned g2;
        const ter_grid *w2 = ter_pager_window(p, &g2);
        if (!w2)
            continue;
        if (!w) {
            ENSURE(ter_vtra_build(w2, &vp, x, y, &m) == TER_OK);
        } else if (g2 != gen) {
            /* the swap: the mesh follows onto the new window incrementally */
            long dr = lround((w2->x0 - wx0) / PG_SP), dc = lround((w2->y0 - wy0) / PG_SP);
            ENSURE(ter_vtra_rebase(&m, w2, dr, dc, x, y, NULL) == TER_OK);
            swaps++;
            rebased += !m.clipped;
        } else {
            ENSURE(ter_vtra_update(&m, x, y, NULL) == TER_OK);
        }
        w = w2;
        gen = g2;
        wx0 = w2->x0;
        wy0 = w2->y0;
        /* the window is the source, post for post and normal for normal */
        for (int r = 0; r < w->rows; r += 7)
            for (int c = 0; c < w->cols; c += 5) {
                double wx = w->x0 + r * PG_SP, wy = w->y0 + c * PG_SP;
                double fr = (wx - src->x0) / PG_SP, fc = (wy - src->y0) / PG_SP;
                if (fr < 0 || fc < 0 || fr > PG_POSTS - 1 || fc > PG_POSTS - 1)
                    continue;
                long si = lround(fr) * PG_POSTS + lround(fc), wi = (long)r * w->cols + c;
                ENSURE(w->elev[wi] == src->elev[si]);
                ENSURE(w->nrm[2 * wi] == src->nrm[2 * si] && w->nrm[2 * wi + 1] == src->nrm[2 * si + 1]);
            }
        ENSURE(ter_vtra_build(w, &vp, x, y, &full) == TER_OK);
        ENSURE(test_same_mesh(&m, &full) == 0);
        /* a held swap never leaves the mesh short of the observer: the old
         * window still holds it unclamped */
        if (waiting) {
            ENSURE(!m.clipped);
            ENSURE(m.pr == (x - w->x0) / w->dy && m.pc == (y - w->y0) / w->dx);
        }
        ter_pager_stats st = ter_pager_get_stats(p);
        ENSURE(st.resident <= 18);
    }
    ENSURE(!bad);
    while (atomic_load(&rd.reads) < 200)
        ;
    atomic_store(&rd.stop, 1);
    pthread_join(th, NULL);
    ENSURE(atomic_load(&rd.bad) == 0);
    ter_pager_stats st = ter_pager_get_stats(p);
    ENSURE(st.loads_failed == 0 && swaps >= 2 && rebased >= 1);
    /* held to the last: with the small mesh (far from the window's edge
     * when a window is finished) every swap waited, and ended only because
     * the observer neared the old window's edge */
    ENSURE(how != PG_SWAP_LAST || vp.horizon > 16 || holds >= swaps);
    char msg[256];
    ter_pager_error(p, msg, sizeof msg);
    ENSURE(msg[0] == '\0');
    test_mesh_free(&m);
    test_mesh_free(&full);
    ter_pager_destroy(p);
    return 0;
}

static int test_paging_flights_across_4x4(void)
{
    ter_grid src;
    ENSURE(pg_source(&src) == 0);
    /* east, west, north, south, and both diagonals: across every seam */
    static const double f[6][4] = {{1.5, 0.3, 1.5, 3.7}, {2.5, 3.7, 2.5, 0.3},
                                   {0.3, 1.4, 3.7, 1.4}, {3.7, 2.6, 0.3, 2.6},
                                   {0.3, 0.3, 3.7, 3.7}, {3.7, 0.4, 0.4, 3.6}};
    /* a mesh that reaches the window's edge (its edge vertices made again at
     * a swap), and one that stays clear of it (the rebase only shifts the
     * post indices, inside the update: the worlds' 513-post cells) */
    static const ter_vtra_params vp[2] = {{64, 3, 1, true, 0.3f}, {16, 2, 1, true, 0.3f}};
    /* each mesh, each flight's swaps taken one of the three ways (G9) */
    for (int q = 0; q < 2; q++)
        for (int k = 0; k < 6; k++)
            ENSURE(pg_fly(&src, &vp[q], f[k][0], f[k][1], f[k][2], f[k][3], (k + q) % 3) == 0);
    /* outside the mosaic the floor is clamped at its edge, as for a grid */
    pg_src s = {&src, -1, -1, -1, -1, 0};
    ter_pager *p = pg_create(&s, 18);
    ENSURE(p);
    ENSURE(pg_same_floor(p, &src, src.x0 - 500, src.y0 + 1234) == 0);
    ENSURE(pg_same_floor(p, &src, src.x0 + 1e6, src.y0 - 1e6) == 0);
    /* with no terrain thread at all (a batch run), reads load on demand */
    ter_pager_stats st = ter_pager_get_stats(p);
    ENSURE(st.reader_waits >= 1 && st.loads_done >= 2);
    ter_pager_destroy(p);
    ter_grid_free(&src);
    return 0;
}

/* G9: ter_vtra_swap_now, what it decides on a mesh in the middle of its
 * window: it waits while the loader is busy or most levels move, for at
 * most TER_SWAP_HOLD frames, and gives up once the observer nears the
 * window's edge; a mesh never built swaps at once. */
static int test_paging_swap_now(void)
{
    ter_grid g;
    ENSURE(pg_source(&g) == 0);
    const ter_vtra_params vp = {64, 3, 1, true, 0.3f};
    ter_mesh m;
    ENSURE(test_mesh_alloc(&m, &vp) == 0);
    const double x = g.x0 + 128.3 * PG_SP, y = g.y0 + 127.6 * PG_SP;
    ENSURE(ter_vtra_build(&g, &vp, x, y, &m) == TER_OK && !m.clipped);
    ENSURE(ter_vtra_swap_now(NULL, x, y, 0, 0) == 1);
    /* nothing moves: at once, unless the loader is busy (up to the limit) */
    ENSURE(ter_vtra_swap_now(&m, x, y, 0, 0) == 1);
    ENSURE(ter_vtra_swap_now(&m, x, y, 0, 1) == 0);
    ENSURE(ter_vtra_swap_now(&m, x, y, TER_SWAP_HOLD - 1, 1) == 0);
    ENSURE(ter_vtra_swap_now(&m, x, y, TER_SWAP_HOLD, 1) == 1);
    /* a coarsest step (4 posts) on: every level moves, so it waits */
    const double x4 = x + 4 * PG_SP, y4 = y + 4 * PG_SP;
    ENSURE(ter_vtra_swap_now(&m, x4, y4, 0, 0) == 0);
    ENSURE(ter_vtra_swap_now(&m, x4, y4, TER_SWAP_HOLD, 0) == 1);
    /* near the window's edge (the outer block within a coarsest step of
     * it, or clamped there): it gives up, whatever else */
    for (int e = 0; e < 4; e++) {
        double ex = e == 0 ? g.x0 + 34 * PG_SP : (e == 1 ? g.x0 + (g.rows - 36) * PG_SP : x);
        double ey = e == 2 ? g.y0 + 33 * PG_SP : (e == 3 ? g.y0 + (g.cols - 35) * PG_SP : y);
        ENSURE(ter_vtra_swap_now(&m, ex, ey, 0, 1) == 1);
    }
    ENSURE(ter_vtra_swap_now(&m, NAN, y, 0, 1) == 1);
    test_mesh_free(&m);
    ter_grid_free(&g);
    return 0;
}

/* The same flight read with and without waiting for the loader, in two
 * pagers: the floors are the same numbers (timing never shows). */
static int test_paging_deterministic(void)
{
    ter_grid src;
    ENSURE(pg_source(&src) == 0);
    pg_src s1 = {&src, -1, -1, -1, -1, 0}, s2 = {&src, -1, -1, -1, -1, 0};
    ter_pager *a = pg_create(&s1, 18), *b = pg_create(&s2, 18);
    ENSURE(a && b);
    const double cw = (PG_N - 1) * PG_SP;
    for (int i = 0; i < 400; i++) {
        double x = src.x0 + (0.2 + i * 0.009) * cw, y = src.y0 + (3.8 - i * 0.0085) * cw;
        ter_pager_update(a, x, y, 50.0);
        if (i % 3 == 0) {
            ter_pager_update(b, x, y, 50.0);
            ter_pager_wait(b);
        }
        float na[3], nb[3];
        double da = ter_pager_depth_normal(a, x, y, na), db = ter_pager_depth_normal(b, x, y, nb);
        ENSURE(da == db && na[0] == nb[0] && na[1] == nb[1] && na[2] == nb[2]);
    }
    ter_pager_destroy(a);
    ter_pager_destroy(b);
    ter_grid_free(&src);
    return 0;
}

/* A cell that fails (an error) or is corrupt (the wrong size) is an error
 * message and a flat floor there; its neighbours and their seams stay. */
static int test_paging_failed_cells_are_flat(void)
{
    ter_grid src;
    ENSURE(pg_source(&src) == 0);
    pg_src s = {&src, 1, 2, 2, 1, 0};
    ter_pager *p = pg_create(&s, 18);
    ENSURE(p);
    const double cw = (PG_N - 1) * PG_SP;
    /* inside the failed cell (1, 2) and the short one (2, 1) */
    double x = src.x0 + 1.5 * cw, y = src.y0 + 2.5 * cw;
    float n[3];
    ENSURE(ter_pager_depth_normal(p, x, y, n) == 250.0);
    ENSURE(n[0] == 0 && n[1] == 0 && n[2] == -1.0f);
    ENSURE(ter_pager_depth_normal(p, src.x0 + 2.5 * cw, src.y0 + 1.5 * cw, n) == 250.0);
    char msg[256];
    ter_pager_error(p, msg, sizeof msg);
    ENSURE(strstr(msg, "cell ") && strstr(msg, "flat floor at 250 m"));
    ENSURE(strstr(msg, "not a raster") || strstr(msg, "posts, not 65 x 65"));
    /* next to them, the data */
    ENSURE(pg_same_floor(p, &src, src.x0 + 1.5 * cw, src.y0 + 1.5 * cw) == 0);
    ENSURE(pg_same_floor(p, &src, src.x0 + 2.5 * cw, src.y0 + 2.5 * cw) == 0);
    /* the window over them: flat where they are, the source elsewhere */
    ter_pager_update(p, x, y, 2.0);
    ter_pager_wait(p);
    const ter_grid *w = ter_pager_window(p, NULL);
    ENSURE(w);
    const long wr = PG_N - 1 + PG_N / 2;                  /* the centre cell's middle row */
    ENSURE(w->elev[wr * w->cols + wr] == -250.0f);         /* cell (1, 2) */
    long west = wr * w->cols + PG_N / 2, si = wr * PG_POSTS + wr; /* cell (1, 1) */
    ENSURE(w->elev[west] == src.elev[si]);
    ter_pager_stats st = ter_pager_get_stats(p);
    ENSURE(st.loads_failed == 2);
    /* failed cells are not retried every frame: the loads stay bounded */
    int loads = atomic_load(&s.loads);
    for (int i = 0; i < 50; i++) {
        ter_pager_update(p, x, y, 2.0);
        ENSURE(ter_pager_depth_normal(p, x, y, NULL) == 250.0);
    }
    ter_pager_wait(p);
    ENSURE(atomic_load(&s.loads) == loads);
    ter_pager_destroy(p);
    ter_grid_free(&src);
    return 0;
}

/* The memory budget: a long flight through 16 cells with room for 18 keeps
 * at most 18 resident, evicting the ones behind, and reads stay exact
 * after a cell was dropped and loaded again. */
static int test_paging_budget(void)
{
    ter_grid src;
    ENSURE(pg_source(&src) == 0);
    pg_src s = {&src, -1, -1, -1, -1, 0};
    ter_pager *p = pg_create(&s, 18);
    ENSURE(p);
    const double cw = (PG_N - 1) * PG_SP;
    /* a lawnmower over the whole mosaic and back */
    for (int leg = 0; leg < 4; leg++)
        for (int i = 0; i <= 40; i++) {
            double x = src.x0 + (0.5 + leg) * cw;
            double fy = leg % 2 ? 3.9 - i * 0.095 : 0.1 + i * 0.095;
            double y = src.y0 + fy * cw;
            ter_pager_update(p, x, y, 10.0);
            ter_pager_wait(p);
            ENSURE(pg_same_floor(p, &src, x + 7, y - 3) == 0);
            ter_pager_stats st = ter_pager_get_stats(p);
            ENSURE(st.resident <= 18);
        }
    ENSURE(pg_same_floor(p, &src, src.x0 + 0.5 * cw, src.y0 + 0.5 * cw) == 0);
    ter_pager_stats st = ter_pager_get_stats(p);
    ENSURE(st.evictions > 0 && st.loads_done > 16);
    ter_pager_destroy(p);
    ter_grid_free(&src);
    return 0;
}

/* The batch look-ahead (no window, as in `run`): cells queued ahead of a
 * flight east along its track are there before the floor reads reach them
 * (no read waits once the look-ahead has been served), within the budget,
 * and the floor is the same numbers as a pager read with no look-ahead at
 * all, whose reads each wait for their cell. */
static int test_paging_look_ahead(void)
{
    ter_grid src;
    ENSURE(pg_source(&src) == 0);
    pg_src s1 = {&src, -1, -1, -1, -1, 0}, s2 = {&src, -1, -1, -1, -1, 0};
    ter_pager *a = pg_create(&s1, 18), *b = pg_create(&s2, 18);
    ENSURE(a && b);
    const double cw = (PG_N - 1) * PG_SP, ve = 0.05 * cw; /* a 20th of a cell a second */
    for (int leg = 0; leg < 2; leg++)
        for (int i = 0; i <= 72; i++) {
            double x = src.x0 + (0.5 + 2 * leg) * cw, y = src.y0 + (0.2 + 0.05 * i) * cw;
            ENSURE(ter_pager_prefetch(a, x, y, 0, ve, 4.0, 100) >= 1);
            ter_pager_wait(a); /* served: the look-ahead early */
            float na[3], nb[3];
            double da = ter_pager_depth_normal(a, x, y, na);
            double db = ter_pager_depth_normal(b, x, y, nb); /* b: never ahead */
            ENSURE(da == db && na[0] == nb[0] && na[1] == nb[1] && na[2] == nb[2]);
            ENSURE(pg_same_floor(a, &src, x + 11, y + 0.3 * cw) == 0);
            ENSURE(ter_pager_get_stats(a).resident <= 18);
        }
    ter_pager_stats sa = ter_pager_get_stats(a), sb = ter_pager_get_stats(b);
    ENSURE(sa.reader_waits == 0);
    ENSURE(sa.prefetched >= 8 && sa.loads_done >= 8 && sa.loads_failed == 0);
    ENSURE(sb.reader_waits >= 8 && sb.prefetched == 0);
    /* nonsense from a blown-up state queues nothing and does not stall */
    ENSURE(ter_pager_prefetch(a, NAN, 0, 1, 1, 10, 100) == 0);
    ENSURE(ter_pager_prefetch(a, src.x0, src.y0, INFINITY, NAN, INFINITY, 100) >= 1);
    ENSURE(ter_pager_prefetch(a, 1e300, -1e300, 1e300, 1e300, 1e6, 100) == 0);
    /* the cap: at most max_wish cells, and at most half the budget */
    ENSURE(ter_pager_prefetch(a, src.x0 + 2 * cw, src.y0 + 2 * cw, 0, 0, 0, 2) == 2);
    ENSURE(ter_pager_prefetch(a, src.x0 + 2 * cw, src.y0 + 2 * cw, 0, 0, 0, 100) <= 9);
    ter_pager_wait(a);
    ter_pager_destroy(a);
    ter_pager_destroy(b);
    ter_grid_free(&src);
    return 0;
}

/* The world `bay` is served through the pager: its floor (wld_floor, what
 * the dynamics' contact and altitude call) equals the grid's bit for bit,
 * on the seams of its 513-post cells too (a 1025-post bay: 2 x 2 cells,
 * the seam through the origin), and outside the grid (clamped). So bay
 * runs give the numbers they gave before the pager. */
static int test_paging_world_bay_floor_is_the_grid(void)
{
    static dyn_vehicle v;
    dyn_error de;
    ENSURE(dyn_vehicle_load_or_default(NULL, &v, &de) == 0);
    wld_world *w = malloc(sizeof *w);
    ENSURE(w);
    wld_options o = {.bay_posts = 1025};
    char msg[512];
    ENSURE(wld_open(w, "bay", &v, &o, msg, sizeof msg) == 0);
    ENSURE(w->pager != NULL);
    const ter_grid *g = &w->grid;
    unsigned k = 7;
    long bad = 0;
    for (int i = 0; i < 4000; i++) {
        k = k * 1103515245u + 12345u;
        double x = ((double)(k >> 8 & 0xffff) / 65535.0 - 0.5) * 1.1 * (g->rows - 1) * g->dy;
        k = k * 1103515245u + 12345u;
        double y = ((double)(k >> 8 & 0xffff) / 65535.0 - 0.5) * 1.1 * (g->cols - 1) * g->dx;
        if (i % 4 == 1)
            x = 0; /* the seam */
        if (i % 4 == 2)
            y = g->y0 + 512 * g->dx;
        double d, n[3];
        int mat;
        float fn[3];
        ENSURE(wld_floor(w, x, y, &d, n, &mat) == 1);
        double e = ter_depth_normal(g, x, y, fn);
        double len = sqrt((double)fn[0] * fn[0] + (double)fn[1] * fn[1] + (double)fn[2] * fn[2]);
        bad += d != e || n[0] != fn[0] / len || n[1] != fn[1] / len || n[2] != fn[2] / len;
    }
    ENSURE(bad == 0);
    ter_pager_stats st = ter_pager_get_stats(w->pager);
    ENSURE(st.loads_done == 4 && st.loads_failed == 0);
    wld_close(w);
    ENSURE(w->pager == NULL);
    free(w);
    return 0;
}

const test_case test_paging_cases[] = {
    {"paging_world_bay_floor_is_the_grid", test_paging_world_bay_floor_is_the_grid},
    {"paging_flights_across_4x4", test_paging_flights_across_4x4},
    {"paging_swap_now", test_paging_swap_now},
    {"paging_deterministic", test_paging_deterministic},
    {"paging_failed_cells_are_flat", test_paging_failed_cells_are_flat},
    {"paging_budget", test_paging_budget},
    {"paging_look_ahead", test_paging_look_ahead},
    {NULL, NULL},
};
