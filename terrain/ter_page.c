/* SPDX-License-Identifier: MIT
 * ter_page.c: cell paging (thesis VIII.C). One loader thread owns the cell
 * cache: it loads cells through the caller's callback and assembles 3x3
 * windows (shared edge posts written once: cell (a, b) of the window starts
 * at post (a (n-1), b (n-1)), normals recomputed across the seams) into a
 * back buffer. The caller's thread only queues wishes and swaps the finished
 * window in at ter_pager_update, so it never waits on a disk. Memory: at most
 * max_cells cells plus two windows, which are made at the first
 * ter_pager_update (a batch run, which only reads floors and prefetches,
 * never has them).
 *
 * Floor reads from other threads (the dynamics) go to the cells themselves,
 * RCU-style: every resident cell is published in a table of atomic
 * pointers (one per cell of the mosaic), a reader counts itself in
 * `readers`, loads the pointer and reads the immutable cell; the loader
 * unpublishes a cell before it drops it and frees it only once it has seen
 * no reader inside (so a reader that found it has finished). A reader that
 * finds no cell asks the loader for it and waits: the answer never depends
 * on timing. A cell that fails to load is published as a flat floor at
 * absent_depth, with the loader's message kept for ter_pager_error. */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* syscall(SYS_gettid) */
#endif
#include "ter.h"
#include "ter_internal.h"

#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

enum { C_EMPTY, C_READY, C_ABSENT, C_LOADING };
enum { W_FREE, W_BUILDING, W_READY };
#define MAXQ 64

typedef struct cell {
    int ci, cj, state;
    unsigned stamp;
    ter_grid *g; /* C_READY: the loaded cell, published in pub[] */
} cell;

#define MAXRETIRED TER_PAGER_RETIRED /* dropped cells a floor read may still hold */

struct ter_pager {
    ter_pager_desc d;
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv, idle_cv;
    int quit, busy;
    cell *cells;
    int qi[MAXQ], qj[MAXQ], nq;
    int want_ci, want_cj, want; /* window wish */
    int front_ci, front_cj, have_front;
    int back_ci, back_cj, back_state;
    ter_grid win[2];  /* made at the first window wish (have_windows) */
    int have_windows;
    int front; /* index of the front window in win[] */
    unsigned gen, stamp;
    ter_pager_stats st;
    /* floor reads (any thread): pub[ci * cells_east + cj] is the resident
     * cell, the flat cell for a failed one, or NULL */
    _Atomic(const ter_grid *) *pub;
    atomic_int readers;
    ter_grid flat;                     /* what a failed cell reads as */
    ter_grid *retired[MAXRETIRED];     /* unpublished, freed once no reader is inside */
    int nretired;
    int dem_i, dem_j, dem;             /* a reader's missing cell, loaded first */
    pthread_cond_t pub_cv;             /* a cell was published */
    char error[256];                   /* the last cell that failed, and why */
};

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static cell *find_cell(ter_pager *p, int ci, int cj)
{
    for (int i = 0; i < p->d.max_cells; i++)
        if (p->cells[i].state != C_EMPTY && p->cells[i].ci == ci && p->cells[i].cj == cj)
            return &p->cells[i];
    return NULL;
}

static int in3x3(int ci, int cj, int wi, int wj)
{
    return abs(ci - wi) <= 1 && abs(cj - wj) <= 1;
}

static long cell_index(const ter_pager *p, int ci, int cj)
{
    return (long)ci * p->d.cells_east + cj;
}

static int in_mosaic(const ter_pager *p, int ci, int cj)
{
    return ci >= 0 && cj >= 0 && ci < p->d.cells_north && cj < p->d.cells_east;
}

static void free_cell_grid(ter_grid *g)
{
    ter_grid_free(g);
    free(g);
}

/* Free the retired cells once no reader is inside: a reader that loaded one
 * of their pointers did so before it was unpublished, so it counted itself
 * before that; seeing the count at 0 afterwards means it has left. Lock
 * held. */
static void reclaim(ter_pager *p)
{
    if (p->nretired == 0 || atomic_load(&p->readers) != 0)
        return;
    for (int i = 0; i < p->nretired; i++)
        free_cell_grid(p->retired[i]);
    p->nretired = 0;
}

/* Take a cell out of the readers' table before it is dropped. Lock held. */
static void unpublish(ter_pager *p, cell *c)
{
    if (in_mosaic(p, c->ci, c->cj))
        atomic_store(&p->pub[cell_index(p, c->ci, c->cj)], NULL);
    if (!c->g)
        return;
    reclaim(p);
    while (p->nretired == MAXRETIRED) { /* readers never stay long inside */
        pthread_mutex_unlock(&p->mu);
        sched_yield();
        pthread_mutex_lock(&p->mu);
        reclaim(p);
    }
    p->retired[p->nretired++] = c->g;
    c->g = NULL;
    reclaim(p);
}

/* A slot for a new cell: an empty one, else the least recently wished cell
 * that no window needs. Worker thread, lock held. */
static cell *slot_for(ter_pager *p)
{
    cell *best = NULL;
    for (int i = 0; i < p->d.max_cells; i++) {
        cell *c = &p->cells[i];
        if (c->state == C_EMPTY)
            return c;
        if ((p->want && in3x3(c->ci, c->cj, p->want_ci, p->want_cj)) ||
            (p->back_state != W_FREE && in3x3(c->ci, c->cj, p->back_ci, p->back_cj)) ||
            (p->dem && c->ci == p->dem_i && c->cj == p->dem_j) || c->state == C_LOADING)
            continue;
        if (!best || c->stamp < best->stamp)
            best = c;
    }
    if (best) {
        unpublish(p, best);
        best->state = C_EMPTY;
        p->st.evictions++;
        p->st.resident--;
    }
    return best;
}

static void load_one(ter_pager *p, int ci, int cj)
{
    /* lock held on entry and exit */
    if (find_cell(p, ci, cj))
        return;
    cell *c = slot_for(p);
    if (!c)
        return; /* cache full of needed cells: retry later */
    c->ci = ci;
    c->cj = cj;
    c->stamp = p->stamp;
    c->state = C_LOADING; /* reserved: not evicted, not yet read */
    c->g = NULL;
    p->st.loading++;
    pthread_mutex_unlock(&p->mu);
    ter_grid *g = calloc(1, sizeof *g);
    ter_error err;
    err.msg[0] = '\0';
    double t0 = now_ms();
    int ok = 0, inside = in_mosaic(p, ci, cj);
    if (inside && g) {
        ok = p->d.load(p->d.user, ci, cj, g, &err) == 0;
        if (ok && (g->rows != p->d.cell_posts || g->cols != p->d.cell_posts)) {
            snprintf(err.msg, sizeof err.msg, "%d x %d posts, not %d x %d", g->cols, g->rows,
                     p->d.cell_posts, p->d.cell_posts);
            ok = 0;
        }
    } else if (inside) {
        snprintf(err.msg, sizeof err.msg, "out of memory");
    }
    double ms = now_ms() - t0;
    if (!ok && g) {
        free_cell_grid(g);
        g = NULL;
    }
    pthread_mutex_lock(&p->mu);
    p->st.loading--;
    if (ok) {
        c->g = g;
        c->state = C_READY;
        p->st.loads_done++;
        p->st.load_ms_ema = p->st.load_ms_ema > 0 ? 0.7 * p->st.load_ms_ema + 0.3 * ms : ms;
        atomic_store(&p->pub[cell_index(p, ci, cj)], g);
    } else {
        c->state = C_ABSENT;
        if (inside) {
            p->st.loads_failed++;
            snprintf(p->error, sizeof p->error, "cell %d,%d: %.180s (a flat floor at %g m there)",
                     ci, cj, err.msg[0] ? err.msg : "cannot be loaded", p->d.absent_depth);
            atomic_store(&p->pub[cell_index(p, ci, cj)], &p->flat);
        }
    }
    p->st.resident++;
    pthread_cond_broadcast(&p->pub_cv);
}

/* The window is a copy of its cells, normals included, so that it and the
 * floor reads see the same posts. */
static void build_window(ter_pager *p, ter_grid *w, int wi, int wj)
{
    const int n = p->d.cell_posts, W = w->cols;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            const cell *c = find_cell(p, wi - 1 + a, wj - 1 + b);
            const ter_grid *src = c && c->state == C_READY ? c->g : &p->flat;
            for (int r = 0; r < n; r++) {
                long o = (long)(a * (n - 1) + r) * W + b * (n - 1), i = (long)r * n;
                memcpy(w->elev + o, src->elev + i, sizeof(float) * (size_t)n);
                memcpy(w->nrm + 2 * o, src->nrm + 2 * i, sizeof(int16_t) * 2 * (size_t)n);
                memcpy(w->flags + o, src->flags + i, (size_t)n);
            }
        }
    w->x0 = p->d.x0 + (double)(wi - 1) * (n - 1) * p->d.dy;
    w->y0 = p->d.y0 + (double)(wj - 1) * (n - 1) * p->d.dx;
    ter__finish_range(w);
}

static void *worker(void *arg)
{
    ter_pager *p = arg;
#if defined(__linux__)
    /* G9: the loader is CPU-bound (copies, normals) for milliseconds per
     * window. Where the cores are all busy it would take whole scheduler
     * slices from the thread that calls ter_pager_update and stall its frame;
     * at nice +10 it gets about a tenth of a contended core instead. Best
     * effort: failure leaves the default priority. */
    (void)setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), 10);
#endif
    pthread_mutex_lock(&p->mu);
    for (;;) {
        reclaim(p);
        while (!p->quit && p->nq == 0 && !p->dem &&
               !(p->want && p->back_state == W_FREE &&
                 !(p->have_front && p->front_ci == p->want_ci && p->front_cj == p->want_cj))) {
            p->busy = 0;
            pthread_cond_broadcast(&p->idle_cv);
            pthread_cond_wait(&p->cv, &p->mu);
        }
        if (p->quit)
            break;
        p->busy = 1;
        /* a reader waiting on a cell first, then the window's cells */
        if (p->dem) {
            int di = p->dem_i, dj = p->dem_j;
            if (!find_cell(p, di, dj))
                load_one(p, di, dj);
            if (find_cell(p, di, dj)) {
                p->dem = 0; /* published (loaded or flat): the reader wakes to it */
                pthread_cond_broadcast(&p->pub_cv);
            } else { /* no slot free: the windows hold them all until a swap */
                pthread_mutex_unlock(&p->mu);
                sched_yield();
                pthread_mutex_lock(&p->mu);
            }
            continue;
        }
        /* window cells */
        int wi = p->want_ci, wj = p->want_cj, need = 0;
        if (p->want) {
            for (int a = -1; a <= 1 && !need; a++)
                for (int b = -1; b <= 1; b++)
                    if (!find_cell(p, wi + a, wj + b)) {
                        load_one(p, wi + a, wj + b);
                        need = 1;
                        break;
                    }
            if (!need && p->back_state == W_FREE &&
                !(p->have_front && p->front_ci == wi && p->front_cj == wj)) {
                p->back_state = W_BUILDING;
                p->back_ci = wi;
                p->back_cj = wj;
                ter_grid *w = &p->win[1 - p->front];
                pthread_mutex_unlock(&p->mu);
                build_window(p, w, wi, wj); /* only this thread changes cells */
                pthread_mutex_lock(&p->mu);
                p->back_state = W_READY;
                p->st.windows_built++;
                continue;
            }
            if (need)
                continue;
        }
        if (p->nq > 0) {
            int ci = p->qi[0], cj = p->qj[0];
            p->nq--;
            memmove(p->qi, p->qi + 1, sizeof(int) * (size_t)p->nq);
            memmove(p->qj, p->qj + 1, sizeof(int) * (size_t)p->nq);
            load_one(p, ci, cj);
        }
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

ter_pager *ter_pager_create(const ter_pager_desc *d, ter_error *err)
{
    if (!d || d->cell_posts < 3 || d->cells_north < 1 || d->cells_east < 1 || !d->load ||
        !(d->dx > 0) || !(d->dy > 0) || d->max_cells < 18) {
        ter__err(err, TER_ERR_ARG, "pager: bad description (cell_posts >= 3, max_cells >= 18)");
        return NULL;
    }
    ter_pager *p = calloc(1, sizeof *p);
    if (!p) {
        ter__err(err, TER_ERR_NOMEM, "pager: out of memory");
        return NULL;
    }
    p->d = *d;
    p->cells = calloc((size_t)d->max_cells, sizeof *p->cells);
    p->pub = calloc((size_t)d->cells_north * (size_t)d->cells_east, sizeof *p->pub);
    if (!p->cells || !p->pub ||
        ter_grid_flat(&p->flat, d->cell_posts, d->cell_posts, d->dx, d->dy, d->absent_depth) !=
            TER_OK) {
        ter_grid_free(&p->flat);
        free(p->pub);
        free(p->cells);
        free(p);
        ter__err(err, TER_ERR_NOMEM, "pager: out of memory for %d x %d cells", d->cells_north,
                 d->cells_east);
        return NULL;
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    pthread_cond_init(&p->idle_cv, NULL);
    pthread_cond_init(&p->pub_cv, NULL);
    atomic_init(&p->readers, 0);
    for (long i = 0; i < (long)d->cells_north * d->cells_east; i++)
        atomic_init(&p->pub[i], NULL);
    if (pthread_create(&p->th, NULL, worker, p) != 0) {
        ter_grid_free(&p->flat);
        free(p->pub);
        free(p->cells);
        free(p);
        ter__err(err, TER_ERR_IO, "pager: cannot start the loader thread");
        return NULL;
    }
    return p;
}

void ter_pager_destroy(ter_pager *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->cv);
    pthread_cond_broadcast(&p->pub_cv);
    pthread_mutex_unlock(&p->mu);
    pthread_join(p->th, NULL);
    /* no reader may be inside now: the caller stops them before this */
    for (int i = 0; i < p->d.max_cells; i++)
        if (p->cells[i].g)
            free_cell_grid(p->cells[i].g);
    for (int i = 0; i < p->nretired; i++)
        free_cell_grid(p->retired[i]);
    ter_grid_free(&p->win[0]);
    ter_grid_free(&p->win[1]);
    ter_grid_free(&p->flat);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->cv);
    pthread_cond_destroy(&p->idle_cv);
    pthread_cond_destroy(&p->pub_cv);
    free(p->pub);
    free(p->cells);
    free(p);
}

static void swap_ready(ter_pager *p)
{
    if (p->back_state == W_READY) {
        p->front = 1 - p->front;
        p->front_ci = p->back_ci;
        p->front_cj = p->back_cj;
        p->have_front = 1;
        p->back_state = W_FREE;
        p->gen++;
        pthread_cond_broadcast(&p->cv);
    }
}

/* The two windows, made at the first wish for one (a window wish's only
 * source is ter_pager_update): 0, or -1 when there is no memory for them
 * (no window is built; the error is kept for ter_pager_error). Lock
 * held. */
static int make_windows(ter_pager *p)
{
    if (p->have_windows)
        return 0;
    const int W = 3 * (p->d.cell_posts - 1) + 1;
    if (ter_grid_create(&p->win[0], W, W, p->d.dx, p->d.dy) != TER_OK ||
        ter_grid_create(&p->win[1], W, W, p->d.dx, p->d.dy) != TER_OK) {
        ter_grid_free(&p->win[0]);
        ter_grid_free(&p->win[1]);
        snprintf(p->error, sizeof p->error,
                 "out of memory for the two %d x %d windows (no window to mesh)", W, W);
        return -1;
    }
    for (int i = 0; i < 2; i++)
        snprintf(p->win[i].report.format, sizeof p->win[i].report.format, "mosaic window");
    p->have_windows = 1;
    return 0;
}

static void enqueue(ter_pager *p, int ci, int cj)
{
    for (int i = 0; i < p->nq; i++)
        if (p->qi[i] == ci && p->qj[i] == cj)
            return;
    cell *c = find_cell(p, ci, cj);
    if (c) {
        c->stamp = p->stamp;
        return;
    }
    if (p->nq < MAXQ) {
        p->qi[p->nq] = ci;
        p->qj[p->nq] = cj;
        p->nq++;
    }
}

static void update(ter_pager *p, double x, double y, double speed, int swap)
{
    const int n = p->d.cell_posts;
    const double cw_n = (n - 1) * p->d.dy, cw_e = (n - 1) * p->d.dx;
    double fr = (x - p->d.x0) / cw_n, fc = (y - p->d.y0) / cw_e;
    int ci = (int)floor(fr), cj = (int)floor(fc);
    pthread_mutex_lock(&p->mu);
    p->stamp++;
    if (swap)
        swap_ready(p);
    /* the trigger: the horizon plus the distance covered while a cell loads
     * (twice the measured load time), the thesis's "extended horizon". */
    double load_s = (p->st.load_ms_ema > 0 ? p->st.load_ms_ema : 50.0) * 2e-3;
    double trig = p->d.horizon_m + (speed > 0 ? speed : 0) * load_s;
    p->st.trigger_m = trig;
    p->want = make_windows(p) == 0;
    p->want_ci = ci;
    p->want_cj = cj;
    for (int a = -1; a <= 1; a++)
        for (int b = -1; b <= 1; b++)
            enqueue(p, ci + a, cj + b);
    /* prefetch the ring around the window where the trigger reaches it */
    for (int a = -2; a <= 2; a++)
        for (int b = -2; b <= 2; b++) {
            if (abs(a) <= 1 && abs(b) <= 1)
                continue;
            int ti = ci + a, tj = cj + b;
            if (ti < 0 || tj < 0 || ti >= p->d.cells_north || tj >= p->d.cells_east)
                continue;
            /* distance from the observer to the edge of the window that
             * cell (ti, tj) would enter: the edge of the current cell */
            double dn = a > 0 ? (ci + 1 - fr) * cw_n : (a < 0 ? (fr - ci) * cw_n : 0);
            double de = b > 0 ? (cj + 1 - fc) * cw_e : (b < 0 ? (fc - cj) * cw_e : 0);
            double dist = fmax(dn, de);
            if (dist < trig && p->nq < MAXQ && p->st.resident + p->nq < p->d.max_cells)
                enqueue(p, ti, tj);
        }
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
}

void ter_pager_update(ter_pager *p, double x, double y, double speed)
{
    update(p, x, y, speed, 1);
}

/* G9: the terrain thread picks the frame of the swap (ter_vtra_swap_now).
 * The front window stays while a finished one waits: the loader builds
 * only into the back buffer, and only once it is free. */
void ter_pager_update_held(ter_pager *p, double x, double y, double speed)
{
    update(p, x, y, speed, 0);
}

int ter_pager_next_ready(ter_pager *p, int *loader_busy)
{
    pthread_mutex_lock(&p->mu);
    int ready = p->back_state == W_READY;
    /* a window wanted and not yet made is the loader's work too (it may not
     * have woken for it yet); never the case while one is ready */
    int window_pending = p->want && (p->back_state == W_BUILDING ||
                                     (p->back_state == W_FREE &&
                                      !(p->have_front && p->front_ci == p->want_ci &&
                                        p->front_cj == p->want_cj)));
    if (loader_busy)
        *loader_busy = p->busy || p->nq > 0 || p->dem || window_pending;
    pthread_mutex_unlock(&p->mu);
    return ready;
}

void ter_pager_take(ter_pager *p)
{
    pthread_mutex_lock(&p->mu);
    swap_ready(p);
    pthread_mutex_unlock(&p->mu);
}

/* The distance from (x, y) to cell (ci, cj)'s footprint (0 inside). */
static double cell_distance(const ter_pager *p, int ci, int cj, double x, double y)
{
    const int n = p->d.cell_posts;
    const double cw_n = (n - 1) * p->d.dy, cw_e = (n - 1) * p->d.dx;
    const double s = p->d.x0 + ci * cw_n, w = p->d.y0 + cj * cw_e;
    const double dn = x < s ? s - x : (x > s + cw_n ? x - s - cw_n : 0);
    const double de = y < w ? w - y : (y > w + cw_e ? y - w - cw_e : 0);
    return sqrt(dn * dn + de * de);
}

/* The cell index along one axis of a position f cells from the origin,
 * kept within a cell of the mosaic so that a wild position converts. */
static int cell_of(double f, int cells)
{
    f = floor(f);
    return f < -1 ? -1 : (f > cells ? cells : (int)f);
}

int ter_pager_prefetch(ter_pager *p, double x, double y, double vn, double ve, double lead_s,
                       int max_wish)
{
    enum { MAXWISH = 128 };
    if (!(isfinite(x) && isfinite(y)))
        return 0;
    if (!(isfinite(vn) && isfinite(ve)))
        vn = ve = 0;
    if (!(lead_s > 0) || !isfinite(lead_s))
        lead_s = 0;
    const int n = p->d.cell_posts;
    const double cw_n = (n - 1) * p->d.dy, cw_e = (n - 1) * p->d.dx;
    const double step = 0.5 * fmin(cw_n, cw_e), h = p->d.horizon_m > 0 ? p->d.horizon_m : 0;
    const double along = hypot(vn, ve) * lead_s;
    /* Points along the track every half cell, from the observer to where it
     * will be in lead_s; each wishes the cells within the horizon of it,
     * nearest track point first, until max_wish distinct cells (at most
     * half the budget, so that the look-ahead never evicts what it has just
     * loaded). */
    int budget = p->d.max_cells / 2;
    budget = max_wish < budget ? max_wish : budget;
    budget = budget < MAXWISH ? budget : MAXWISH;
    const int pts = along > 0 ? (int)fmin(64, ceil(along / step)) + 1 : 1;
    const int reach = (int)fmin(8, ceil(h / fmin(cw_n, cw_e))) + 1;
    int wi[MAXWISH], wj[MAXWISH], wished = 0;
    pthread_mutex_lock(&p->mu);
    p->stamp++;
    for (int k = 0; k < pts && wished < budget; k++) {
        const double t = pts > 1 ? (double)k / (pts - 1) : 0;
        const double px = x + vn * lead_s * t, py = y + ve * lead_s * t;
        const int ci = cell_of((px - p->d.x0) / cw_n, p->d.cells_north);
        const int cj = cell_of((py - p->d.y0) / cw_e, p->d.cells_east);
        for (int a = -reach; a <= reach && wished < budget; a++)
            for (int b = -reach; b <= reach && wished < budget; b++) {
                const int ti = ci + a, tj = cj + b;
                if (!in_mosaic(p, ti, tj) || cell_distance(p, ti, tj, px, py) > h)
                    continue;
                int seen = 0;
                for (int q = 0; q < wished && !seen; q++)
                    seen = wi[q] == ti && wj[q] == tj;
                if (seen)
                    continue;
                wi[wished] = ti;
                wj[wished++] = tj;
                const int before = p->nq;
                enqueue(p, ti, tj); /* a resident cell: only its stamp renewed */
                p->st.prefetched += p->nq > before;
            }
    }
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
    return wished;
}

const ter_grid *ter_pager_window(ter_pager *p, unsigned *gen)
{
    pthread_mutex_lock(&p->mu);
    const ter_grid *g = p->have_front ? &p->win[p->front] : NULL;
    if (gen)
        *gen = p->gen;
    pthread_mutex_unlock(&p->mu);
    return g;
}

void ter_pager_wait(ter_pager *p)
{
    pthread_mutex_lock(&p->mu);
    for (;;) {
        swap_ready(p);
        int pending = p->nq > 0 || p->busy || p->dem || p->back_state != W_FREE ||
                      (p->want && !(p->have_front && p->front_ci == p->want_ci &&
                                    p->front_cj == p->want_cj));
        if (!pending)
            break;
        pthread_cond_broadcast(&p->cv);
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += 20 * 1000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&p->idle_cv, &p->mu, &ts);
    }
    pthread_mutex_unlock(&p->mu);
}

/* The memory the pager holds (ter_pager_stats.resident_bytes): its cells'
 * posts, normals and flags (9 bytes a post), loaded or retired, the two
 * windows once made (windows 1) and the flat cell. Lock held. */
static size_t cell_bytes(const ter_pager *p, long cells, int windows)
{
    const size_t n = (size_t)p->d.cell_posts, W = 3 * (n - 1) + 1;
    return ((size_t)cells * n * n + (windows ? 2 * W * W : 0) + n * n) * 9;
}

ter_pager_stats ter_pager_get_stats(ter_pager *p)
{
    pthread_mutex_lock(&p->mu);
    ter_pager_stats s = p->st;
    long held = p->nretired;
    for (int i = 0; i < p->d.max_cells; i++)
        held += p->cells[i].g != NULL;
    s.resident_bytes = cell_bytes(p, held, p->have_windows);
    s.windows_allocated = p->have_windows != 0;
    s.budget_bytes = cell_bytes(p, (long)p->d.max_cells + MAXRETIRED, 1);
    pthread_mutex_unlock(&p->mu);
    return s;
}

/* The cell holding the quad around (x, y), clamped to the mosaic as
 * ter_depth_normal clamps to a grid: the quad's south-west post (r, c) and
 * fractions (tr, tc) in the mosaic, computed exactly as for one grid. */
static void locate(const ter_pager *p, double x, double y, int *ci, int *cj, int *r, int *c,
                   double *tr, double *tc)
{
    const int n = p->d.cell_posts;
    long rows = (long)p->d.cells_north * (n - 1) + 1, cols = (long)p->d.cells_east * (n - 1) + 1;
    if (p->d.posts_north >= 2 && p->d.posts_north < rows)
        rows = p->d.posts_north;
    if (p->d.posts_east >= 2 && p->d.posts_east < cols)
        cols = p->d.posts_east;
    double fr = (x - p->d.x0) / p->d.dy, fc = (y - p->d.y0) / p->d.dx;
    if (!(fr >= 0))
        fr = 0;
    if (fr > rows - 1)
        fr = (double)(rows - 1);
    if (!(fc >= 0))
        fc = 0;
    if (fc > cols - 1)
        fc = (double)(cols - 1);
    long R = (long)floor(fr), C = (long)floor(fc);
    R = R > rows - 2 ? rows - 2 : R;
    C = C > cols - 2 ? cols - 2 : C;
    *tr = fr - (double)R;
    *tc = fc - (double)C;
    *ci = (int)(R / (n - 1));
    *cj = (int)(C / (n - 1));
    *r = (int)(R - (long)*ci * (n - 1));
    *c = (int)(C - (long)*cj * (n - 1));
}

/* A floor read where its cell is published (lock-free, RCU-style: see the
 * top of the file): 1 and *d, or 0 when the cell is absent, with where the
 * read lies in *q for the caller that waits for it. */
typedef struct floor_at {
    int ci, cj, r, c;
    double tr, tc;
} floor_at;

static int read_published(ter_pager *p, double x, double y, float n[3], double *d, floor_at *q)
{
    locate(p, x, y, &q->ci, &q->cj, &q->r, &q->c, &q->tr, &q->tc);
    _Atomic(const ter_grid *) *slot = &p->pub[cell_index(p, q->ci, q->cj)];
    atomic_fetch_add(&p->readers, 1);
    const ter_grid *g = atomic_load(slot);
    if (g)
        *d = ter__bilinear_at(g, q->r, q->c, q->tr, q->tc, n);
    atomic_fetch_sub(&p->readers, 1);
    return g != NULL;
}

double ter_pager_depth_normal(ter_pager *p, double x, double y, float n[3])
{
    floor_at q;
    double d = NAN;
    if (read_published(p, x, y, n, &d, &q))
        return d;
    _Atomic(const ter_grid *) *slot = &p->pub[cell_index(p, q.ci, q.cj)];
    const ter_grid *g;
    /* not resident: the loader loads it first; read it under the lock, in
     * which it cannot be dropped */
    pthread_mutex_lock(&p->mu);
    p->st.reader_waits++;
    while (!(g = atomic_load(slot)) && !p->quit) {
        p->dem = 1;
        p->dem_i = q.ci;
        p->dem_j = q.cj;
        pthread_cond_broadcast(&p->cv);
        pthread_cond_wait(&p->pub_cv, &p->mu);
    }
    d = p->d.absent_depth;
    if (g)
        d = ter__bilinear_at(g, q.r, q.c, q.tr, q.tc, n);
    else if (n) /* the pager is being destroyed */
        n[0] = n[1] = 0, n[2] = -1;
    pthread_mutex_unlock(&p->mu);
    return d;
}

double ter_pager_depth_peek(ter_pager *p, double x, double y, float n[3])
{
    floor_at q;
    double d = NAN;
    return read_published(p, x, y, n, &d, &q) ? d : NAN;
}

void ter_pager_error(ter_pager *p, char *buf, size_t size)
{
    pthread_mutex_lock(&p->mu);
    snprintf(buf, size, "%s", p->error);
    pthread_mutex_unlock(&p->mu);
}
