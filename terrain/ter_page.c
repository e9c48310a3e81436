/* SPDX-License-Identifier: MIT
 * ter_page.c: cell paging (thesis VIII.C). One loader thread owns the cell
 * cache: it loads cells through the caller's callback and assembles 3x3
 * windows (shared edge posts written once: cell (a, b) of the window starts
 * at post (a (n-1), b (n-1)), normals recomputed across the seams) into a
 * back buffer. The caller's thread only queues wishes and swaps the finished
 * window in at ter_pager_update, so it never waits on a disk. Memory: at most
 * max_cells cells plus two windows. */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* syscall(SYS_gettid) */
#endif
#include "ter.h"
#include "ter_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

enum { C_EMPTY, C_READY, C_ABSENT };
enum { W_FREE, W_BUILDING, W_READY };
#define MAXQ 64

typedef struct cell {
    int ci, cj, state;
    unsigned stamp;
    ter_grid g;
} cell;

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
    ter_grid win[2];
    int front; /* index of the front window in win[] */
    unsigned gen, stamp;
    ter_pager_stats st;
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
            (p->back_state != W_FREE && in3x3(c->ci, c->cj, p->back_ci, p->back_cj)))
            continue;
        if (!best || c->stamp < best->stamp)
            best = c;
    }
    if (best) {
        ter_grid_free(&best->g);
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
    c->state = C_ABSENT; /* reserve */
    p->st.loading++;
    pthread_mutex_unlock(&p->mu);
    ter_grid g;
    memset(&g, 0, sizeof g);
    ter_error err;
    double t0 = now_ms();
    int ok = 0;
    if (ci >= 0 && cj >= 0 && ci < p->d.cells_north && cj < p->d.cells_east)
        ok = p->d.load(p->d.user, ci, cj, &g, &err) == 0 && g.rows == p->d.cell_posts &&
             g.cols == p->d.cell_posts;
    double ms = now_ms() - t0;
    if (!ok && g.elev)
        ter_grid_free(&g);
    pthread_mutex_lock(&p->mu);
    p->st.loading--;
    if (ok) {
        c->g = g;
        c->state = C_READY;
        p->st.loads_done++;
        p->st.load_ms_ema = p->st.load_ms_ema > 0 ? 0.7 * p->st.load_ms_ema + 0.3 * ms : ms;
    } else {
        p->st.loads_failed += ci >= 0 && cj >= 0 && ci < p->d.cells_north && cj < p->d.cells_east;
    }
    p->st.resident++;
}

static void build_window(ter_pager *p, ter_grid *w, int wi, int wj)
{
    const int n = p->d.cell_posts, W = w->cols;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            const cell *c = find_cell(p, wi - 1 + a, wj - 1 + b);
            for (int r = 0; r < n; r++) {
                float *dst = w->elev + (long)(a * (n - 1) + r) * W + b * (n - 1);
                if (c && c->state == C_READY)
                    memcpy(dst, c->g.elev + (long)r * n, sizeof(float) * (size_t)n);
                else
                    for (int k = 0; k < n; k++)
                        dst[k] = (float)-p->d.absent_depth;
            }
        }
    w->x0 = p->d.x0 + (double)(wi - 1) * (n - 1) * p->d.dy;
    w->y0 = p->d.y0 + (double)(wj - 1) * (n - 1) * p->d.dx;
    memset(w->flags, 0, (size_t)W * W);
    ter__finish_range(w);
    ter__compute_normals(w, 0, w->rows);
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
        while (!p->quit && p->nq == 0 &&
               !(p->want && p->back_state == W_FREE &&
                 !(p->have_front && p->front_ci == p->want_ci && p->front_cj == p->want_cj))) {
            p->busy = 0;
            pthread_cond_broadcast(&p->idle_cv);
            pthread_cond_wait(&p->cv, &p->mu);
        }
        if (p->quit)
            break;
        p->busy = 1;
        /* window cells first */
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
    int W = 3 * (d->cell_posts - 1) + 1;
    if (!p->cells || ter_grid_create(&p->win[0], W, W, d->dx, d->dy) != TER_OK ||
        ter_grid_create(&p->win[1], W, W, d->dx, d->dy) != TER_OK) {
        ter_grid_free(&p->win[0]);
        free(p->cells);
        free(p);
        ter__err(err, TER_ERR_NOMEM, "pager: out of memory for %d x %d windows", W, W);
        return NULL;
    }
    for (int i = 0; i < 2; i++)
        snprintf(p->win[i].report.format, sizeof p->win[i].report.format, "mosaic window");
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    pthread_cond_init(&p->idle_cv, NULL);
    if (pthread_create(&p->th, NULL, worker, p) != 0) {
        ter_grid_free(&p->win[0]);
        ter_grid_free(&p->win[1]);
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
    pthread_mutex_unlock(&p->mu);
    pthread_join(p->th, NULL);
    for (int i = 0; i < p->d.max_cells; i++)
        if (p->cells[i].state == C_READY)
            ter_grid_free(&p->cells[i].g);
    ter_grid_free(&p->win[0]);
    ter_grid_free(&p->win[1]);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->cv);
    pthread_cond_destroy(&p->idle_cv);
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

void ter_pager_update(ter_pager *p, double x, double y, double speed)
{
    const int n = p->d.cell_posts;
    const double cw_n = (n - 1) * p->d.dy, cw_e = (n - 1) * p->d.dx;
    double fr = (x - p->d.x0) / cw_n, fc = (y - p->d.y0) / cw_e;
    int ci = (int)floor(fr), cj = (int)floor(fc);
    pthread_mutex_lock(&p->mu);
    p->stamp++;
    swap_ready(p);
    /* the trigger: the horizon plus the distance covered while a cell loads
     * (twice the measured load time), the thesis's "extended horizon". */
    double load_s = (p->st.load_ms_ema > 0 ? p->st.load_ms_ema : 50.0) * 2e-3;
    double trig = p->d.horizon_m + (speed > 0 ? speed : 0) * load_s;
    p->st.trigger_m = trig;
    p->want = 1;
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
        int pending = p->nq > 0 || p->busy || p->back_state != W_FREE ||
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

ter_pager_stats ter_pager_get_stats(ter_pager *p)
{
    pthread_mutex_lock(&p->mu);
    ter_pager_stats s = p->st;
    pthread_mutex_unlock(&p->mu);
    return s;
}
