/* SPDX-License-Identifier: MIT
 * The terrain thread: VTRA meshes around the observer, handed to the render
 * thread through a triple buffer of meshes.
 *
 * Inputs (observer, settings, frame time) arrive under a mutex: they change
 * at most once a frame, so a lock is cheap there and keeps them consistent
 * with each other. The output, the mesh, is large and must never make the
 * render thread wait: three mesh buffers rotate by an atomic index exchange
 * exactly like eng_triple (eng_buffers.c), so the builder always owns one,
 * the reader one, and the third is the newest finished mesh. A buffer that
 * comes back to the builder was built two generations ago with (usually)
 * the same parameters, so ter_vtra_update can bring it up to date
 * incrementally. */
#define _GNU_SOURCE
#include "eng.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FRESH 4u

typedef struct mesh_buf {
    eng_terrain_mesh out;
    uint32_t *culled;
    size_t culled_cap;
    bool valid; /* built at least once (ter_vtra_update needs that) */
    unsigned grid_gen;  /* the pager window's generation it was built on */
    double grid_x0, grid_y0; /* and that window's origin (a window buffer is reused) */
} mesh_buf;

struct eng_terrain {
    eng_terrain_def def;
    pthread_t thread;
    pthread_mutex_t lock;
    pthread_cond_t wake;      /* inputs changed, or quit */
    pthread_cond_t published; /* a mesh was published */
    /* inputs, under lock */
    eng_observer obs;
    bool have_obs;
    eng_terrain_settings settings;
    double frame_ms;
    uint64_t input_gen;     /* bumped by every input change */
    uint64_t built_gen;     /* input_gen the last published mesh answered */
    bool quit;
    int chosen_h, chosen_l; /* what auto-resolution chose */
    char error[256];
    char placement[160]; /* under lock */

    mesh_buf bufs[3];
    _Atomic unsigned middle;
    unsigned back, front;
    bool reader_has;
    uint64_t generation;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

eng_terrain_def eng_terrain_default_def(void)
{
    eng_terrain_def d;
    memset(&d, 0, sizeof d);
    d.settings.vtra = ter_vtra_default();
    d.settings.auto_res = false;
    d.settings.cull = true;
    d.auto_params = ter_auto_default();
    return d;
}

static void free_buf(mesh_buf *b)
{
    free(b->out.mesh.verts);
    free(b->out.mesh.index);
    free(b->out.mesh.blocks);
    free(b->culled);
    memset(b, 0, sizeof *b);
}

/* Make sure the buffer can hold a mesh with these parameters; a buffer is
 * only ever grown by the thread that owns it (the builder). */
static int ensure_capacity(mesh_buf *b, const ter_vtra_params *p)
{
    size_t nv, nt, nb;
    if (ter_vtra_capacity(p, &nv, &nt, &nb) != TER_OK)
        return -1;
    ter_mesh *m = &b->out.mesh;
    if (m->vert_cap < nv) {
        ter_vertex *v = realloc(m->verts, nv * sizeof *v);
        if (!v)
            return -1;
        m->verts = v;
        m->vert_cap = nv;
        b->valid = false;
    }
    if (m->tri_cap < nt) {
        uint32_t *i = realloc(m->index, nt * 3 * sizeof *i);
        uint32_t *c = realloc(b->culled, nt * 3 * sizeof *c);
        if (!i || !c) {
            if (i)
                m->index = i;
            if (c)
                b->culled = c;
            return -1;
        }
        m->index = i;
        b->culled = c;
        m->tri_cap = nt;
        b->culled_cap = nt;
        b->valid = false;
    }
    if (m->block_cap < nb) {
        ter_block *bl = realloc(m->blocks, nb * sizeof *bl);
        if (!bl)
            return -1;
        m->blocks = bl;
        m->block_cap = nb;
        b->valid = false;
    }
    return 0;
}

static bool same_params(const ter_vtra_params *a, const ter_vtra_params *b)
{
    return a->horizon == b->horizon && a->levels == b->levels && a->max_res == b->max_res &&
           a->morph == b->morph && a->morph_band == b->morph_band;
}

/* The largest level count <= want that the horizon and finest step allow
 * (the thesis: the core at least 4 posts wide). */
static int fit_levels(int horizon, int max_res, int want)
{
    int L = want < 1 ? 1 : want;
    while (L > 1 && horizon / (max_res << (L - 1)) < 4)
        L--;
    return L;
}

/* The azimuth span of the ground the frustum sees, for the sector clip.
 * A level camera sees hfov; one pitched down sees a wider footprint near
 * its nadir (issue 19 item 11: at a long orbit distance the near ground
 * fell outside an hfov-wide wedge and was not drawn). The corner rays are
 * F +- tan(hfov/2) R +- tan(vfov/2) U; their horizontal forward part is at
 * least cos(pitch) - |sin(pitch)| tan(vfov/2), and where that reaches zero
 * the footprint surrounds the camera: no sector clip (2 pi). */
static double sector_fov(const eng_observer *o)
{
    const double ta = tan(0.5 * o->hfov), tb = tan(0.5 * o->vfov);
    const double fwd = cos(o->pitch) - fabs(sin(o->pitch)) * tb;
    if (fwd <= 1e-3)
        return 2 * 3.14159265358979323846;
    const double span = 2 * atan(ta / fwd) + 0.02; /* and a margin for the edges */
    return span < 2 * 3.14159265358979323846 ? span : 2 * 3.14159265358979323846;
}

static void build_one(eng_terrain *t, const ter_grid *g, unsigned grid_gen, double *last_t,
                      ter_auto_state *as)
{
    pthread_mutex_lock(&t->lock);
    eng_observer o = t->obs;
    eng_terrain_settings st = t->settings;
    double frame_ms = t->frame_ms;
    uint64_t gen = t->input_gen;
    pthread_mutex_unlock(&t->lock);

    ter_vtra_params p = st.vtra;
    double now = now_s();
    if (st.auto_res) {
        float n[3];
        double floor = ter_depth_normal(g, o.x, o.y, n);
        double alt = isfinite(floor) ? floor - o.z : 1e6;
        double slope = fabs(n[2]) > 1e-6 ? sqrt(n[0] * n[0] + n[1] * n[1]) / fabs(n[2]) : 10;
        *as = ter_auto_step(&t->def.auto_params, *as, alt, slope, frame_ms, now - *last_t);
        p.horizon = as->horizon;
        p.levels = as->levels;
    }
    *last_t = now;
    p.levels = fit_levels(p.horizon, p.max_res > 0 ? p.max_res : 1, p.levels);

    mesh_buf *b = &t->bufs[t->back];
    if (ensure_capacity(b, &p) != 0) {
        pthread_mutex_lock(&t->lock);
        snprintf(t->error, sizeof t->error,
                 "terrain: cannot build a mesh with horizon %d, %d levels, step %d (bad "
                 "parameters or out of memory)",
                 p.horizon, p.levels, p.max_res);
        t->built_gen = gen; /* answered (with an error), so waiters return */
        pthread_cond_broadcast(&t->published);
        pthread_mutex_unlock(&t->lock);
        return;
    }
    double t0 = now_s();
    ter_mesh *m = &b->out.mesh;
    bool same = b->valid && same_params(&m->p, &p);
    bool incremental = same && m->grid == g && b->grid_gen == grid_gen;
    ter_status rc;
    if (incremental) {
        rc = ter_vtra_update(m, o.x, o.y, NULL);
    } else if (same && t->def.pager) {
        /* a new pager window: the mesh carried onto it (G9, no hitch) */
        long dr = lround((g->x0 - b->grid_x0) / g->dy), dc = lround((g->y0 - b->grid_y0) / g->dx);
        rc = ter_vtra_rebase(m, g, dr, dc, o.x, o.y, NULL);
        incremental = true;
    } else {
        rc = ter_vtra_build(g, &p, o.x, o.y, m);
    }
    b->grid_gen = grid_gen;
    b->grid_x0 = g->x0;
    b->grid_y0 = g->y0;
    if (rc != TER_OK) {
        b->valid = false;
        pthread_mutex_lock(&t->lock);
        snprintf(t->error, sizeof t->error, "terrain: mesh build failed (status %d)", (int)rc);
        t->built_gen = gen;
        pthread_cond_broadcast(&t->published);
        pthread_mutex_unlock(&t->lock);
        return;
    }
    b->valid = true;
    pthread_mutex_lock(&t->lock);
    t->error[0] = '\0';
    pthread_mutex_unlock(&t->lock);
    eng_terrain_mesh *out = &b->out;
    if (st.cull) {
        ter_frustum fr = {o.x, o.y, o.z, o.heading, o.pitch, o.hfov, o.vfov, o.far_dist};
        out->draw_tris = ter_cull(m, true, o.heading, sector_fov(&o), &fr, b->culled, b->culled_cap,
                                  &out->cull);
        out->draw_index = b->culled;
    } else {
        memset(&out->cull, 0, sizeof out->cull);
        out->draw_index = m->index;
        out->draw_tris = m->tri_count;
    }
    out->used = st;
    out->used.vtra = p;
    out->at = o;
    out->generation = ++t->generation;
    out->build_ms = (now_s() - t0) * 1e3;
    out->incremental = incremental;
    out->grid = g;

    unsigned old = atomic_exchange_explicit(&t->middle, t->back | FRESH, memory_order_acq_rel);
    t->back = old & 3u;
    pthread_mutex_lock(&t->lock);
    t->built_gen = gen;
    t->chosen_h = p.horizon;
    t->chosen_l = p.levels;
    pthread_cond_broadcast(&t->published);
    pthread_mutex_unlock(&t->lock);
}

static void *terrain_main(void *arg)
{
    eng_terrain *t = arg;
    char why[160] = "unpinned";
    if (t->def.pin) {
        eng_topo *topo = eng_topo_create();
        eng_topo_pin_self(topo, ENG_ROLE_TERRAIN, 0, why, sizeof why);
        eng_topo_destroy(topo);
    }
    pthread_mutex_lock(&t->lock);
    snprintf(t->placement, sizeof t->placement, "%s", why);
    pthread_mutex_unlock(&t->lock);
    ter_auto_state as = {t->def.settings.vtra.horizon, t->def.settings.vtra.levels, 0, 0};
    double last_t = now_s();
    unsigned window_gen = 0;
    int held = 0; /* frames a finished window has waited (ter_vtra_swap_now) */
    const ter_grid *grid = t->def.grid;
    for (;;) {
        pthread_mutex_lock(&t->lock);
        /* With a pager, wake now and then to follow its loads. */
        while (!t->quit && (!t->have_obs || t->built_gen == t->input_gen)) {
            if (t->def.pager && t->have_obs) {
                struct timespec ts;
                clock_gettime(CLOCK_REALTIME, &ts);
                ts.tv_nsec += 50000000L;
                if (ts.tv_nsec >= 1000000000L) {
                    ts.tv_sec++;
                    ts.tv_nsec -= 1000000000L;
                }
                pthread_cond_timedwait(&t->wake, &t->lock, &ts);
                break;
            }
            pthread_cond_wait(&t->wake, &t->lock);
        }
        bool quit = t->quit;
        eng_observer o = t->obs;
        bool have = t->have_obs;
        pthread_mutex_unlock(&t->lock);
        if (quit)
            break;
        if (!have)
            continue;
        if (t->def.pager) {
            /* G9: a finished window is swapped in on a light frame (the
             * back buffer's mesh says which levels move), as in `auvsim
             * bench paging` */
            ter_pager_update_held(t->def.pager, o.x, o.y, o.speed);
            int busy = 0;
            if (ter_pager_next_ready(t->def.pager, &busy)) {
                const mesh_buf *b = &t->bufs[t->back];
                const ter_mesh *m =
                    b->valid && b->grid_gen == window_gen ? &b->out.mesh : NULL;
                if (ter_vtra_swap_now(m, o.x, o.y, held, busy)) {
                    ter_pager_take(t->def.pager);
                    held = 0;
                } else {
                    held++;
                }
            }
            unsigned gen = 0;
            const ter_grid *w = ter_pager_window(t->def.pager, &gen);
            if (!w) {
                /* no window yet: let the loader work (it runs at a lower
                 * priority; spinning here would starve it) */
                ter_pager_wait(t->def.pager);
                continue;
            }
            grid = w;
            window_gen = gen;
        }
        build_one(t, grid, window_gen, &last_t, &as);
    }
    return NULL;
}

eng_terrain *eng_terrain_create(const eng_terrain_def *def, eng_error *err)
{
    if (!def->grid && !def->pager) {
        snprintf(err->msg, sizeof err->msg, "terrain thread: no grid and no pager");
        return NULL;
    }
    if (ter_vtra_capacity(&def->settings.vtra, NULL, NULL, NULL) != TER_OK) {
        snprintf(err->msg, sizeof err->msg,
                 "terrain thread: bad VTRA parameters (horizon %d, %d levels, step %d)",
                 def->settings.vtra.horizon, def->settings.vtra.levels,
                 def->settings.vtra.max_res);
        return NULL;
    }
    eng_terrain *t = calloc(1, sizeof *t);
    if (!t) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return NULL;
    }
    t->def = *def;
    t->settings = def->settings;
    t->chosen_h = def->settings.vtra.horizon;
    t->chosen_l = def->settings.vtra.levels;
    pthread_mutex_init(&t->lock, NULL);
    pthread_cond_init(&t->wake, NULL);
    pthread_cond_init(&t->published, NULL);
    t->back = 0;
    atomic_init(&t->middle, 1);
    t->front = 2;
    if (pthread_create(&t->thread, NULL, terrain_main, t) != 0) {
        snprintf(err->msg, sizeof err->msg, "cannot start the terrain thread");
        pthread_cond_destroy(&t->published);
        pthread_cond_destroy(&t->wake);
        pthread_mutex_destroy(&t->lock);
        free(t);
        return NULL;
    }
    return t;
}

void eng_terrain_destroy(eng_terrain *t)
{
    if (!t)
        return;
    pthread_mutex_lock(&t->lock);
    t->quit = true;
    pthread_cond_broadcast(&t->wake);
    pthread_mutex_unlock(&t->lock);
    pthread_join(t->thread, NULL);
    for (int i = 0; i < 3; i++)
        free_buf(&t->bufs[i]);
    pthread_cond_destroy(&t->published);
    pthread_cond_destroy(&t->wake);
    pthread_mutex_destroy(&t->lock);
    free(t);
}

void eng_terrain_set_observer(eng_terrain *t, const eng_observer *o)
{
    pthread_mutex_lock(&t->lock);
    if (!t->have_obs || memcmp(&t->obs, o, sizeof *o) != 0) {
        t->obs = *o;
        t->have_obs = true;
        t->input_gen++;
        pthread_cond_signal(&t->wake);
    }
    pthread_mutex_unlock(&t->lock);
}

void eng_terrain_set_settings(eng_terrain *t, const eng_terrain_settings *s)
{
    pthread_mutex_lock(&t->lock);
    t->settings = *s;
    t->input_gen++;
    pthread_cond_signal(&t->wake);
    pthread_mutex_unlock(&t->lock);
}

void eng_terrain_frame_time(eng_terrain *t, double frame_ms)
{
    pthread_mutex_lock(&t->lock);
    t->frame_ms = frame_ms;
    /* Only auto-resolution reads it: a new frame time is a new input
     * then (the level count may change), not otherwise. */
    if (t->settings.auto_res) {
        t->input_gen++;
        pthread_cond_signal(&t->wake);
    }
    pthread_mutex_unlock(&t->lock);
}

const eng_terrain_mesh *eng_terrain_acquire(eng_terrain *t, bool *fresh)
{
    bool got = false;
    if (atomic_load_explicit(&t->middle, memory_order_acquire) & FRESH) {
        unsigned old = atomic_exchange_explicit(&t->middle, t->front, memory_order_acq_rel);
        t->front = old & 3u;
        got = true;
        t->reader_has = true;
    }
    if (fresh)
        *fresh = got;
    return t->reader_has ? &t->bufs[t->front].out : NULL;
}

void eng_terrain_wait_current(eng_terrain *t)
{
    pthread_mutex_lock(&t->lock);
    uint64_t want = t->input_gen;
    while (t->have_obs && t->built_gen < want && !t->quit)
        pthread_cond_wait(&t->published, &t->lock);
    pthread_mutex_unlock(&t->lock);
}

void eng_terrain_chosen(eng_terrain *t, int *horizon, int *levels)
{
    pthread_mutex_lock(&t->lock);
    if (horizon)
        *horizon = t->chosen_h;
    if (levels)
        *levels = t->chosen_l;
    pthread_mutex_unlock(&t->lock);
}

void eng_terrain_error(eng_terrain *t, char *buf, size_t size)
{
    pthread_mutex_lock(&t->lock);
    snprintf(buf, size, "%s", t->error);
    pthread_mutex_unlock(&t->lock);
}

void eng_terrain_placement(eng_terrain *t, char *buf, size_t size)
{
    pthread_mutex_lock(&t->lock);
    snprintf(buf, size, "%s", t->placement[0] ? t->placement : "starting");
    pthread_mutex_unlock(&t->lock);
}
