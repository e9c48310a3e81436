/* SPDX-License-Identifier: MIT
 * The mission in the window (issue 11, "Piloting"): the gnc autopilot flies
 * a mission in the window's sim, the pilot can take over and hand back, a
 * Mission panel shows where it stands, and the path is drawn over the
 * scene and the map.
 *
 * Who owns what (docs/pilot.md, "Missions in the window"):
 *   - the dynamics thread owns the pilot (gnc_pilot) of the sim it steps:
 *     eng_sim calls the controller at the start of every step, takes the
 *     take-over / hand-back as an ENG_CMD_CONTROL between steps, and has
 *     the report below written into each snapshot;
 *   - the render thread copies that report out of the snapshot it draws
 *     (under the panel lock), so the panel and the path are of the very
 *     step drawn, and nothing is shared with the dynamics thread;
 *   - the main thread asks for take-over and hand-back through the queue.
 * The sim restarts on Record and Stop (ui_app.c): the new one gets its own
 * slot, filled from the report of the state it starts from, so the old
 * and the new sim never touch the same pilot and the mission's time goes
 * on (base). */
#include "ui_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(ui_mission_report) <= ENG_CONTROL_REPORT_MAX,
               "the mission report must fit the snapshot's controller bytes");

typedef struct ui_mission {
    const gnc_mission *m;
    dyn_vehicle v;  /* the design's copy: the app's takes on-line edits */
    dyn_env env;    /* the world's, with the mission's current */
    ui_mission_report live[2]; /* dynamics thread's: one per sim, alternating */
    int slot, next;            /* the running sim's slot; the one being made */
    ui_mission_report view;    /* from the snapshot drawn (under a->lock) */
    ui_mission_report start;   /* main thread: the slot being made, as it starts */
    long seen_events;          /* render thread: events already on the status line */
    long missed_events;        /* render thread: events that came and went between two
                                  frames (more than UI_MISSION_RECENT): never drawn */
    bool manual_asked;         /* main thread (under a->lock) */
} ui_mission;

/* ------------------------------------------------- dynamics thread */

static void mission_control(void *ctx, int vehicle, uint64_t n, const dyn_state *s,
                            dyn_command *cmd)
{
    ui_mission_report *L = ctx;
    (void)vehicle; /* the window flies one vehicle */
    /* The state at the start of step n is the one `mission run` checks
     * after step n - 1, at the same time: the same collision events. */
    gnc_contact_watch_step(&L->contacts, &L->pilot, L->pilot.v, s, L->pilot.env,
                           (double)(L->base + n) * L->pilot.dt);
    gnc_pilot_control(&L->pilot, L->base + n, s, cmd);
}

/* Key 0: manual on / off; key 1 + k: fault kind k (gnc_fault_kind) struck
 * from the window with `value` (ui_mission_strike_fault). */
static void mission_command(void *ctx, uint64_t n, int key, double value)
{
    ui_mission_report *L = ctx;
    if (key == 0)
        gnc_pilot_set_manual(&L->pilot, L->base + n, value != 0);
    else
        gnc_pilot_strike_fault(&L->pilot, (double)(L->base + n) * L->pilot.dt, key - 1, value);
}

bool ui_mission_strike_fault(ui_app *a, int kind, double value)
{
    if (!a->mission || !a->sim)
        return false;
    const eng_cmd c = {ENG_CMD_CONTROL, 1 + kind, value, -1.0};
    if (!eng_sim_command(a->sim, &c))
        return false;
    a->commands_sent++;
    return true;
}

/* Each sensor's good samples, and when their count last grew (the
 * Sensors panel's age of a value). */
static void take_sensors(ui_mission_report *L)
{
    const gnc_sensors *z = &L->pilot.sensors;
    for (int i = 0; i < GNC_SENSOR_COUNT; i++) {
        const long good = z->s[i].samples - z->s[i].dropped;
        if (good != L->sensor_good[i] || (good > 0 && L->sensor_good_t[i] < 0)) {
            L->sensor_good[i] = good;
            L->sensor_good_t[i] = good > 0 ? L->pilot.meas.t : -1;
        }
    }
}

/* The TAN cloud out of the filter (this thread's) into the report, as
 * offsets from its weighted mean (floats hold them to well under a
 * millimetre). The filter moves its particles only at a terrain update,
 * where their mean becomes the estimate; between updates the estimate
 * dead-reckons on, so the window draws the cloud about the estimate: where
 * the next update will have moved it before it weighs them. */
static void take_particles(ui_mission_report *L)
{
    const double *x, *y, *w;
    const int n = gnc_nav_particles(&L->pilot.nav, &x, &y, &w);
    L->particle_total = n;
    L->particle_count = 0;
    if (n <= 0)
        return;
    double mx = 0, my = 0, sw = 0;
    for (int i = 0; i < n; i++) {
        mx += w[i] * x[i];
        my += w[i] * y[i];
        sw += w[i];
    }
    if (!(sw > 0))
        return;
    mx /= sw;
    my /= sw;
    const int every = (n + UI_MISSION_PARTICLES - 1) / UI_MISSION_PARTICLES;
    for (int i = 0; i < n && L->particle_count < UI_MISSION_PARTICLES; i += every) {
        L->particle_dxy[L->particle_count][0] = (float)(x[i] - mx);
        L->particle_dxy[L->particle_count][1] = (float)(y[i] - my);
        L->particle_count++;
    }
}

static size_t mission_report(void *ctx, uint64_t n, const dyn_state *s, void *out, size_t size)
{
    ui_mission_report *L = ctx;
    gnc_event e;
    while (gnc_pilot_next_event(&L->pilot, &e)) {
        if (L->recent_count == UI_MISSION_RECENT) {
            memmove(&L->recent[0], &L->recent[1], (UI_MISSION_RECENT - 1) * sizeof e);
            L->recent_count--;
        }
        L->recent[L->recent_count++] = e;
        L->events_total++;
    }
    L->step = L->base + n;
    take_sensors(L);
    take_particles(L);
    if (!L->done && L->pilot.phase == GNC_PHASE_DONE) {
        /* `mission run` stops after the step in which the pilot finished:
         * this one. */
        L->done = true;
        L->done_step = L->step;
        L->done_state = *s;
    }
    if (size < sizeof *L)
        return 0;
    memcpy(out, L, sizeof *L);
    return sizeof *L;
}

/* ------------------------------------------------- main thread */

int ui_mission_create(ui_app *a, dyn_state *init, dyn_command *cmd, char *err, size_t err_size)
{
    const gnc_mission *m = a->def.mission;
    if (!m)
        return 0;
    if (a->def.tape_path) {
        snprintf(err, err_size, "--mission and --tape: a tape's commands would fight the "
                                "autopilot (replay a mission's tape with --tape alone)");
        return -1;
    }
    ui_mission *mi = calloc(1, sizeof *mi);
    if (!mi) {
        snprintf(err, err_size, "out of memory");
        return -1;
    }
    a->mission = mi;
    mi->m = m;
    mi->v = a->veh;
    /* The world's current is the mission's, in the sim and the pilot's
     * env alike, as `mission run` has it. */
    memcpy(a->world.env.current, m->current, sizeof m->current);
    /* The mission's obstacles are solid in the window's world too. */
    a->world.env.obstacles = m->fx.obstacle_count ? m->fx.obstacles : NULL;
    a->world.env.obstacle_count = m->fx.obstacle_count;
    mi->env = a->world.env;
    const double dt = eng_sim_default_def().fleet.dt;
    const double max_dt = dyn_env_max_dt(&mi->env, DYN_RK4);
    if (dt > max_dt * (1 + 1e-12)) {
        snprintf(err, err_size, "%s: the %s world's contacts need dt <= %g s; the window steps "
                                "at %g s",
                 m->path, a->world.name, max_dt, dt);
        return -1;
    }
    gnc_error ge;
    if (gnc_pilot_init(&mi->live[0].pilot, m, &mi->v, &mi->env, dt, a->def.mission_rate_hz, -1,
                       &ge) != 0) {
        snprintf(err, err_size, "%s", ge.msg);
        return -1;
    }
    /* The seed of the mission's random factors (the sonar's noise): 0, as
     * `mission run` has it by default. */
    gnc_pilot_set_seed(&mi->live[0].pilot, 0);
    gnc_contact_watch_init(&mi->live[0].contacts);
    for (int i = 0; i < m->step_count; i++)
        if (m->steps[i].min_altitude > 0 && !mi->env.floor && !mi->env.pool) {
            fprintf(stderr, "%s:%d: warning: min_altitude: the %s world has no floor to "
                            "measure it against: not checked\n",
                    m->path, m->steps[i].line, a->world.name);
            break;
        }
    for (int i = 0; i < GNC_SENSOR_COUNT; i++)
        mi->live[0].sensor_good_t[i] = -1;
    mi->slot = -1;
    mi->view = mi->live[0];
    *init = m->start;
    *cmd = m->start_cmd;
    return 0;
}

void ui_mission_destroy(ui_app *a)
{
    /* The navigation filter's particles (dvl/tan missions) are one heap
     * block that every copy of the pilot (live[], view, start) points at:
     * freed once, after the sim stopped. */
    if (a->mission)
        gnc_pilot_free(&a->mission->live[0].pilot);
    free(a->mission);
    a->mission = NULL;
}

void ui_mission_sim_def(ui_app *a, eng_sim_def *d)
{
    ui_mission *mi = a->mission;
    if (!mi || d->tape)
        return;
    pthread_mutex_lock(&a->lock);
    mi->next = mi->slot < 0 ? 0 : 1 - mi->slot;
    ui_mission_report *L = &mi->live[mi->next];
    if (mi->slot >= 0)
        *L = mi->view; /* the pilot as it was at the state drawn */
    L->base = L->step;
    mi->start = *L; /* the new sim's thread owns *L once it runs */
    pthread_mutex_unlock(&a->lock);
    d->fleet.control = mission_control;
    d->fleet.control_ctx = L;
    d->control_command = mission_command;
    d->control_report = mission_report;
}

void ui_mission_sim_started(ui_app *a)
{
    ui_mission *mi = a->mission;
    if (!mi)
        return;
    pthread_mutex_lock(&a->lock);
    mi->slot = mi->next;
    mi->view = mi->start;
    pthread_mutex_unlock(&a->lock);
    /* The new sim starts in the mode the pilot last asked for. */
    if (mi->manual_asked != (mi->view.pilot.manual != 0)) {
        const eng_cmd c = {ENG_CMD_CONTROL, 0, mi->manual_asked ? 1.0 : 0.0, -1.0};
        if (a->sim && eng_sim_command(a->sim, &c))
            a->commands_sent++;
    }
}

bool ui_mission_flying(const ui_app *a) { return a->mission && !a->mission->manual_asked; }

void ui_mission_set_manual(ui_app *a, bool manual)
{
    ui_mission *mi = a->mission;
    if (!mi) {
        snprintf(a->status, sizeof a->status, "no mission: the pilot flies (pilot --mission F)");
        return;
    }
    if (manual == mi->manual_asked)
        return;
    const eng_cmd c = {ENG_CMD_CONTROL, 0, manual ? 1.0 : 0.0, -1.0};
    if (!a->sim || !eng_sim_command(a->sim, &c)) {
        snprintf(a->status, sizeof a->status, "command queue full: %s not sent",
                 manual ? "take-over" : "hand-back");
        return;
    }
    a->commands_sent++;
    mi->manual_asked = manual;
    if (manual) {
        /* The keys and sliders fly on from what the autopilot commanded. */
        a->cmd = a->snap.cmd;
        snprintf(a->status, sizeof a->status,
                 "taken over: you fly (the autopilot stands by; A hands back)");
    } else {
        snprintf(a->status, sizeof a->status,
                 "handed back: the autopilot flies the current leg (C takes over)");
    }
}

/* ------------------------------------------------- render thread */

void ui_mission_take(ui_app *a, const eng_snapshot *s)
{
    ui_mission *mi = a->mission;
    if (!mi || s->control_size != sizeof(ui_mission_report))
        return;
    memcpy(&mi->view, s->control, sizeof mi->view);
    const ui_mission_report *v = &mi->view;
    if (v->events_total > mi->seen_events && v->recent_count > 0) {
        const gnc_event *e = &v->recent[v->recent_count - 1];
        snprintf(a->status, sizeof a->status, "mission t %.1f s: %s (line %d) %s", e->t, e->kind,
                 e->leg, e->detail);
    }
    if (v->events_total - mi->seen_events > v->recent_count)
        mi->missed_events += v->events_total - mi->seen_events - v->recent_count;
    mi->seen_events = v->events_total;
}

bool ui_mission_get(const ui_app *a, ui_mission_report *out)
{
    if (!a->mission)
        return false;
    ui_app *w = (ui_app *)a; /* the lock only */
    pthread_mutex_lock(&w->lock);
    *out = a->mission->view;
    pthread_mutex_unlock(&w->lock);
    return true;
}

static const char *phase_name(const gnc_pilot *p)
{
    switch (p->phase) {
    case GNC_PHASE_RUNNING: return p->manual ? "manual (mission running)" : "running";
    case GNC_PHASE_ABORTING: return p->manual ? "manual (aborting)" : "aborting: surfacing";
    case GNC_PHASE_DONE: return p->manual ? "manual (mission done)" : "done";
    }
    return "?";
}

static const char *kind_name(gnc_step_kind k)
{
    return k == GNC_STEP_GOTO     ? "goto"
           : k == GNC_STEP_LOITER ? "loiter"
           : k == GNC_STEP_FIX    ? "gps_fix"
                                  : "surface";
}

void ui_mission_summary(const ui_app *a, char *buf, size_t size, bool *aborted)
{
    buf[0] = '\0';
    *aborted = false;
    ui_mission_report r;
    if (!ui_mission_get(a, &r))
        return;
    const gnc_pilot *p = &r.pilot;
    const double dt = a->def_dt > 0 ? a->def_dt : 0.01;
    *aborted = p->aborted != 0;
    if (r.done)
        snprintf(buf, size, "mission \"%s\": %s at t = %.1f s; final position %.1f %.1f m, "
                 "depth %.2f m; %ld events",
                 a->mission->m->name, p->aborted ? "ABORTED" : "completed",
                 (double)r.done_step * dt, r.done_state.pos[0], r.done_state.pos[1],
                 r.done_state.pos[2], r.events_total);
    else
        snprintf(buf, size, "mission \"%s\": %s at t = %.1f s (not finished), line %d; %ld events",
                 a->mission->m->name, phase_name(p), (double)r.step * dt,
                 p->step >= 0 && p->step < p->m->step_count ? p->m->steps[p->step].line : 0,
                 r.events_total);
}

#define PANEL_EVENTS 5

void ui_mission_panel_text(const ui_app *a, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    const ui_mission *mi = a->mission;
    if (!mi) {
        ui_kv_put(buf, size, &len, "Mission", "none (auvsim pilot --mission F)");
        return;
    }
    const ui_mission_report *r = &mi->view;
    const gnc_pilot *p = &r->pilot;
    const gnc_mission *m = mi->m;
    const dyn_state *s = &a->snap.state;
    const double dt = a->def_dt > 0 ? a->def_dt : 0.01;
    ui_kv_put(buf, size, &len, "Mission", "%s", m->name[0] ? m->name : m->path);
    ui_kv_put(buf, size, &len, "Phase", "%s%s", phase_name(p),
        mi->manual_asked != (p->manual != 0) ? " (asked: changing)" : "");
    const gnc_step *st = p->step >= 0 && p->step < m->step_count ? &m->steps[p->step] : NULL;
    if (!st)
        ui_kv_put(buf, size, &len, "Leg", "not begun (t %.1f s)", (double)r->step * dt);
    else if (st->kind == GNC_STEP_GOTO)
        ui_kv_put(buf, size, &len, "Leg", "line %d: goto %g %g (%d/%d)", st->line, st->x1,
                  st->y1, p->step + 1, m->step_count);
    else if (st->kind == GNC_STEP_LOITER)
        ui_kv_put(buf, size, &len, "Leg", "line %d: loiter %.0f of %g s (%d/%d)", st->line,
            (double)r->step * dt - p->t_step, st->seconds, p->step + 1, m->step_count);
    else
        ui_kv_put(buf, size, &len, "Leg", "line %d: %s (%d/%d)", st->line, kind_name(st->kind),
            p->step + 1, m->step_count);
    ui_kv_put(buf, size, &len, "Heading", "ref %.1f deg, now %.1f", ui_heading_deg(p->ref.psi),
              ui_heading_deg(a->snap.heading));
    if (st && st->altitude_mode) {
        const double fl = ui_floor_depth(a, s->pos[0], s->pos[1]);
        if (isfinite(fl))
            ui_kv_put(buf, size, &len, "Altitude", "ref %g m, now %.1f, z ref %.1f", st->alt,
                      fl - s->pos[2], p->ref.z);
        else
            ui_kv_put(buf, size, &len, "Altitude", "hold %g m: depth ref %.1f m", st->alt, p->ref.z);
    } else {
        ui_kv_put(buf, size, &len, "Depth", "ref %.1f m, now %.1f m", p->ref.z, s->pos[2]);
    }
    ui_kv_put(buf, size, &len, "Speed", "ref %.2f m/s, now %.2f", p->ref.stop ? 0.0 : p->ref.u,
        s->nu[0]);
    if (p->have_line && st && st->kind == GNC_STEP_GOTO) {
        const double xt = gnc_cross_track(p->line[0], p->line[1], p->line[2], p->line[3],
                                          s->pos[0], s->pos[1], NULL);
        ui_kv_put(buf, size, &len, "Cross-track", "est %+.2f m, true %+.2f m", p->xte_est, xt);
        const double u = s->nu[0] > 0.1 ? s->nu[0] : 0;
        if (u > 0)
            ui_kv_put(buf, size, &len, "To go", "%.1f m, about %.0f s", p->along_left,
                p->along_left / u);
        else
            ui_kv_put(buf, size, &len, "To go", "%.1f m", p->along_left);
    } else if (st && st->kind == GNC_STEP_LOITER) {
        ui_kv_put(buf, size, &len, "Cross-track", "%+.2f m off the circle (estimate)", p->xte_est);
        ui_kv_put(buf, size, &len, "To go", "%.0f s of loiter", st->seconds - ((double)r->step * dt - p->t_step));
    } else {
        ui_kv_put(buf, size, &len, "Cross-track", "no leg");
        ui_kv_put(buf, size, &len, "To go", "-");
    }
    const double en = hypot(p->nav.pos[0] - s->pos[0], p->nav.pos[1] - s->pos[1]);
    ui_kv_put(buf, size, &len, "Navigator", "%s N %.1f E %.1f",
              p->nav.mode == GNC_NAV_DEAD_RECKONING ? "dead reckoning"
                                                    : gnc_nav_mode_name(p->nav.mode),
              p->nav.pos[0], p->nav.pos[1]);
    /* The error against the truth, and the 95 % ellipse's semi-axes drawn
     * around the estimate (ui_navdraw.c). */
    double maj = 0, mnr = 0, ang = 0;
    if (ui_nav_cov_ellipse(&p->nav, &maj, &mnr, &ang))
        ui_kv_put(buf, size, &len, "Nav error", "%.2f m, 95%% %.1f x %.1f m", en, maj, mnr);
    else
        ui_kv_put(buf, size, &len, "Nav error", "%.2f m", en);
    ui_kv_put(buf, size, &len, "Abort", "%s", p->abort_reason[0] ? p->abort_reason : "none");
    const long missed = a->mission ? a->mission->missed_events : 0;
    if (missed > 0)
        ui_kv_put(buf, size, &len, "Events", "%ld (the last below; %ld came faster than the "
                  "frames and were never shown)", r->events_total, missed);
    else
        ui_kv_put(buf, size, &len, "Events", "%ld (the last below)", r->events_total);
    const int first = r->recent_count > PANEL_EVENTS ? r->recent_count - PANEL_EVENTS : 0;
    for (int i = first; i < r->recent_count; i++) {
        const gnc_event *e = &r->recent[i];
        char t[32];
        snprintf(t, sizeof t, "%.1f", e->t);
        ui_kv_put(buf, size, &len, t, "%s L%d %s", e->kind, e->leg, e->detail);
    }
}

int ui_mission_panel_content_h(const ui_app *a)
{
    /* Without a mission the panel has one line to say so. */
    return (a->mission ? 12 + PANEL_EVENTS : 1) * a->line_h + 6;
}

void ui_mission_panel_draw(ui_app *a, float x, float y, float w)
{
    static char text[4096]; /* render thread, lock held */
    ui_mission_panel_text(a, text, sizeof text);
    ui_kv_draw(a, text, x, y, w);
}

/* The depth a leg's end is drawn at: its depth, or its altitude above the
 * floor there (the vehicle's depth where the floor is unknown). */
static double leg_depth(const ui_app *a, const gnc_step *st, double x, double y)
{
    if (!st->altitude_mode)
        return st->z;
    const double fl = ui_floor_depth(a, x, y);
    return isfinite(fl) ? fl - st->alt : a->snap.state.pos[2];
}

static void circle(ren_ctx *r, const ren_camera *c, double x, double y, double z, double rad,
                   float width, ren_rgba col)
{
    enum { K = 48 };
    ren_pos pts[K + 1];
    for (int k = 0; k <= K; k++) {
        const double ang = 2 * DYN_PI * k / K;
        pts[k] = (ren_pos){x + rad * cos(ang), y + rad * sin(ang), z};
    }
    ren_2d_polyline_world(r, c, pts, K + 1, width, col);
}

void ui_mission_draw_path(ui_app *a, const ren_scene *sc)
{
    const ui_mission *mi = a->mission;
    if (!mi)
        return;
    ren_ctx *r = a->ren;
    const ren_camera *c = &sc->cam;
    const gnc_mission *m = mi->m;
    const gnc_pilot *p = &mi->view.pilot;
    const ren_rgba done = {0.45f, 0.60f, 0.55f, 0.8f}, ahead = {0.30f, 0.95f, 0.55f, 0.95f},
                   now = {1.0f, 0.90f, 0.20f, 1.0f};
    const int cur = p->step;
    for (int i = 0; i < m->step_count; i++) {
        const gnc_step *st = &m->steps[i];
        const ren_rgba col = i == cur ? now : i < cur ? done : ahead;
        if (st->kind == GNC_STEP_GOTO) {
            const ren_pos seg[2] = {{st->x0, st->y0, leg_depth(a, st, st->x0, st->y0)},
                                    {st->x1, st->y1, leg_depth(a, st, st->x1, st->y1)}};
            ren_2d_polyline_world(r, c, seg, 2, i == cur ? 3.0f : 2.0f, col);
            ren_2d_marker_world(r, c, seg[1], REN_MARK_RING, i == cur ? 18.0f : 11.0f, 0, col);
        } else if (st->kind == GNC_STEP_LOITER) {
            const double z = leg_depth(a, st, st->x1, st->y1);
            circle(r, c, st->x1, st->y1, z, st->loiter_radius, i == cur ? 3.0f : 2.0f, col);
            ren_2d_marker_world(r, c, (ren_pos){st->x1, st->y1, z}, REN_MARK_CROSS, 10.0f, 0,
                                col);
        }
    }
    /* The mission's obstacles (outlined at their centre's depth: rings for
     * spheres and cylinders, the box's footprint) and the sonar's last
     * returns (placed by the navigator's estimate, as the pilot sees them). */
    const ren_rgba obst = {1.0f, 0.35f, 0.30f, 0.95f}, echo = {1.0f, 0.65f, 0.90f, 1.0f};
    for (int i = 0; i < m->fx.obstacle_count; i++) {
        const dyn_obstacle *o = &m->fx.obstacles[i];
        if (o->shape == DYN_OBST_BOX) {
            const double cy = cos(o->yaw), sy = sin(o->yaw);
            ren_pos box[5];
            for (int k = 0; k < 5; k++) {
                const double l = (k == 0 || k == 3 || k == 4) ? o->half[0] : -o->half[0];
                const double w = (k == 0 || k == 1 || k == 4) ? o->half[1] : -o->half[1];
                box[k] = (ren_pos){o->c[0] + l * cy - w * sy, o->c[1] + l * sy + w * cy, o->c[2]};
            }
            ren_2d_polyline_world(r, c, box, 5, 2.0f, obst);
        } else {
            circle(r, c, o->c[0], o->c[1], o->c[2], o->radius, 2.0f, obst);
        }
    }
    const gnc_sonar *so = &p->fx.sonar;
    for (int i = 0; i < so->count && i < GNC_SONAR_MAX_BEAMS; i++)
        if (so->r[i].hit)
            ren_2d_marker_world(r, c, (ren_pos){so->r[i].point[0], so->r[i].point[1], so->r[i].point[2]},
                                REN_MARK_DOT, i == so->nearest ? 7.0f : 4.0f, 0, echo);
    /* The navigator's estimate against the truth, its 95 % ellipse and
     * the TAN particles. */
    ui_nav_draw(a, c, &mi->view);
}

const ui_mission_report *ui_mission_view(const ui_app *a)
{
    return a->mission ? &a->mission->view : NULL;
}
