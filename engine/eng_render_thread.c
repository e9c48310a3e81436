/* SPDX-License-Identifier: MIT
 * The render thread: a plain loop around ui/'s frame callback (eng.h). The
 * thread owns whatever GL context start() makes current; nothing here
 * touches GL. */
#include "eng.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct eng_render {
    eng_render_def def;
    pthread_t thread;
    _Atomic bool quit;
    _Atomic bool finished;
    _Atomic bool placed; /* placement is written, then this is set */
    char placement[160];
};

static void *render_main(void *arg)
{
    eng_render *r = arg;
    if (r->def.pin) {
        eng_topo *t = eng_topo_create();
        eng_topo_pin_self(t, ENG_ROLE_RENDER, 0, r->placement, sizeof r->placement);
        eng_topo_destroy(t);
    } else {
        snprintf(r->placement, sizeof r->placement, "unpinned");
    }
    atomic_store_explicit(&r->placed, true, memory_order_release);
    if (r->def.start)
        r->def.start(r->def.user);
    while (!atomic_load(&r->quit))
        if (!r->def.frame(r->def.user))
            break;
    if (r->def.stop)
        r->def.stop(r->def.user);
    atomic_store(&r->finished, true);
    return NULL;
}

eng_render *eng_render_create(const eng_render_def *def, eng_error *err)
{
    if (!def || !def->frame) {
        if (err)
            snprintf(err->msg, sizeof err->msg, "render thread: no frame callback");
        return NULL;
    }
    eng_render *r = calloc(1, sizeof *r);
    if (!r) {
        if (err)
            snprintf(err->msg, sizeof err->msg, "render thread: out of memory");
        return NULL;
    }
    r->def = *def;
    atomic_init(&r->quit, false);
    atomic_init(&r->finished, false);
    atomic_init(&r->placed, false);
    if (pthread_create(&r->thread, NULL, render_main, r) != 0) {
        if (err)
            snprintf(err->msg, sizeof err->msg, "render thread: pthread_create failed");
        free(r);
        return NULL;
    }
    return r;
}

void eng_render_destroy(eng_render *r)
{
    if (!r)
        return;
    atomic_store(&r->quit, true);
    pthread_join(r->thread, NULL);
    free(r);
}

bool eng_render_finished(const eng_render *r)
{
    return atomic_load(&((eng_render *)r)->finished);
}

void eng_render_placement(const eng_render *r, char *buf, size_t size)
{
    if (atomic_load_explicit(&((eng_render *)r)->placed, memory_order_acquire))
        snprintf(buf, size, "%s", r->placement);
    else
        snprintf(buf, size, "starting");
}
