/* SPDX-License-Identifier: MIT
 * The Engine panel's figures (issue 22): the threads of the main job as
 * they run, from the snapshot the render thread drew last (so what the
 * panel shows is what the dynamics thread measured and published, never a
 * read of its live counters) and the placements the main thread copied.
 * `auvsim pilot --verbose` prints the same lines on exit. */
#include "ui_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void put(char *buf, size_t size, size_t *len, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static void put(char *buf, size_t size, size_t *len, const char *key, const char *fmt, ...)
{
    if (*len >= size)
        return;
    int k = snprintf(buf + *len, size - *len, "%s\t", key);
    if (k < 0)
        return;
    *len += (size_t)k < size - *len ? (size_t)k : size - *len;
    if (*len >= size)
        return;
    va_list ap;
    va_start(ap, fmt);
    k = vsnprintf(buf + *len, size - *len, fmt, ap);
    va_end(ap);
    if (k < 0)
        return;
    *len += (size_t)k < size - *len ? (size_t)k : size - *len;
    if (*len + 1 < size) {
        buf[(*len)++] = '\n';
        buf[*len] = '\0';
    }
}

/* One line per placement part ("dynamics (thread 0) core 0; worker 1 ..."). */
static void put_placement(char *buf, size_t size, size_t *len, const char *key, const char *s)
{
    char tmp[640];
    snprintf(tmp, sizeof tmp, "%s", s[0] ? s : "starting");
    char *save = NULL;
    int k = 0;
    for (char *t = strtok_r(tmp, ";", &save); t; t = strtok_r(NULL, ";", &save), k++) {
        while (*t == ' ')
            t++;
        put(buf, size, len, k ? "" : key, "%s", t);
    }
}

void ui_engine_report(const ui_app *a, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    const eng_run_stats *st = &a->snap.run;
    const int workers = st->threads > 1 ? st->threads - 1 : 0;
    if (st->threads <= 0)
        put(buf, size, &len, "Mode", "%s (starting)", eng_mode_name(a->def.mode));
    else if (workers == 0)
        put(buf, size, &len, "Mode", "%s: the dynamics thread alone", eng_mode_name((eng_mode)st->mode));
    else
        put(buf, size, &len, "Mode", "%s: dynamics + %d worker%s", eng_mode_name((eng_mode)st->mode),
            workers, workers == 1 ? "" : "s");
    if (st->threads > 0)
        put(buf, size, &len, "Scheduling", "%s", st->rt_priority > 0 ? "real time (SCHED_FIFO), dynamics and workers" : "normal priority");
    put(buf, size, &len, "Barrier rounds", "%.2f a step, wait mean %.1f us, worst %.0f us",
        st->rounds_per_step, st->bar_mean_wait_s * 1e6, st->bar_max_wait_s * 1e6);
    put(buf, size, &len, "Dynamics CPU", "%.1f %% of a core, step %.0f us wall", st->cpu_share * 100,
        st->step_mean_s * 1e6);
    put(buf, size, &len, "Late steps", "%llu, slipped %.3f s", (unsigned long long)a->snap.late_steps,
        a->snap.slipped_s);
    const double dt = a->def_dt > 0 ? a->def_dt : 0.01;
    put(buf, size, &len, "Frame age", "%.1f ms: %.2f steps, %.2f frames", a->frame_age_ms,
        a->frame_age_ms * 1e-3 / dt, a->frame_ms_ema > 0 ? a->frame_age_ms / a->frame_ms_ema : 0.0);
    put_placement(buf, size, &len, "Placement", a->place_fleet);
    put(buf, size, &len, "Terrain thread", "%s", a->place_terrain[0] ? a->place_terrain : "none");
    put(buf, size, &len, "Render thread", "%s", a->place_render[0] ? a->place_render : "the caller's");
}

int ui_engine_lines(const ui_app *a)
{
    static char buf[2048]; /* callers hold a->lock */
    ui_engine_report(a, buf, sizeof buf);
    int n = 0;
    for (const char *c = buf; *c; c++)
        n += *c == '\n';
    return n;
}
