/* SPDX-License-Identifier: MIT
 * The piloting app: the world (vehicle, terrain or pool), the sim and the
 * terrain thread, input -> commands, the frame, and the run loop.
 *
 * Recording and playing restart the sim: eng_sim takes its recorder and its
 * tape at creation, so pressing Record starts a new eng_sim from the state
 * shown (the newest snapshot) with record_path set, and its tape starts
 * with that state as its init line, which is what makes a replay exact.
 * Stop restarts it once more without recorder or tape (closing the tape
 * with its end line); Play starts one from the tape's own init line. */
#define _GNU_SOURCE
#include "ui_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

ui_def ui_default_def(void)
{
    ui_def d;
    memset(&d, 0, sizeof d);
    d.cookie = UI_DEF_COOKIE;
    d.world = "bay";
    d.width = 1280;
    d.height = 720;
    d.view = REN_VIEW_ORBIT;
    d.window = true;
    d.threaded = true;
    d.vsync = true;
    d.time_scale = 1.0;
    d.effects = REN_FX_ALL;
    /* The design card's shape: six equation workers at barriers feeding
     * the dynamics thread (engine.md says why it costs little at 100 Hz). */
    d.mode = ENG_MODE_EQUATIONS;
    d.workers = 6;
    d.auto_res = true;
    /* A real-time simulator: the dynamics thread (2 % of a core) must not
     * wait behind other work for its 10 ms deadlines. */
    d.rt_priority = 10;
    return d;
}

static void status(ui_app *a, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void status(ui_app *a, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(a->status, sizeof a->status, fmt, ap);
    va_end(ap);
}

/* --start: a bay landmark or "X,Y"; 20 m above the floor there (half the
 * depth where it is shallower than 40 m), heading def->start_heading. */
static int start_at(ui_app *a, const ui_def *def, dyn_state *init, char *err, size_t err_size)
{
    double x = NAN, y = NAN;
    char tail;
    if (sscanf(def->start, "%lf,%lf%c", &x, &y, &tail) != 2) {
        ter_bay_desc bd = ter_bay_default();
        if (def->bay_posts > 0)
            bd.posts = def->bay_posts;
        ter_bay_landmark lm[TER_BAY_LANDMARKS];
        const int n = ter_bay_landmarks(&bd, lm, TER_BAY_LANDMARKS);
        for (int i = 0; i < n; i++)
            if (strcmp(def->start, lm[i].name) == 0)
                x = lm[i].x, y = lm[i].y;
        if (!isfinite(x)) {
            snprintf(err, err_size, "--start: '%s' is neither X,Y (m) nor a bay landmark "
                     "(origin, canyon_head, canyon_shelf, canyon_shelf_break, canyon_slope, "
                     "canyon_mouth, fan, coast_east)", def->start);
            return -1;
        }
    }
    const double fl = wld_depth(&a->world, x, y);
    if (!(isfinite(fl) && fl > 4)) {
        snprintf(err, err_size, "--start: %.1f, %.1f is outside the grid or on land (floor %.1f m)",
                 x, y, fl);
        return -1;
    }
    init->pos[0] = x;
    init->pos[1] = y;
    init->pos[2] = fl - 20 > fl * 0.5 ? fl - 20 : fl * 0.5;
    init->quat[0] = cos(def->start_heading / 2);
    init->quat[1] = init->quat[2] = 0;
    init->quat[3] = sin(def->start_heading / 2);
    return 0;
}

double ui_floor_depth(const ui_app *a, double x, double y)
{
    if (a->pool)
        return fabs(x) <= REN_POOL_LENGTH_M / 2 && fabs(y) <= REN_POOL_WIDTH_M / 2 ? REN_POOL_DEPTH_M
                                                                                   : NAN;
    /* the render thread's read: never waits for a tiles cell's load */
    return a->have_grid ? wld_depth_now(&a->world, x, y) : NAN;
}

/* ------------------------------------------------------------ the sim */

static void snapshot_from_state(ui_app *a, const dyn_state *st, const dyn_command *cmd)
{
    memset(&a->snap, 0, sizeof a->snap);
    a->snap.state = *st;
    a->snap.cmd = *cmd;
    dyn_state_hmatrix(st, a->snap.hmatrix);
    dyn_state_euler(st, &a->snap.phi, &a->snap.theta, &a->snap.psi);
    a->snap.heading = dyn_heading(st);
}

/* Start a sim from (init, cmd) with an optional tape and recorder and
 * swap it in; the old one is stopped (its tape closed). Main thread. */
static int restart_sim(ui_app *a, const dyn_state *init, const dyn_command *cmd,
                       const dyn_tape *tape, const char *record)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = &a->veh;
    d.fleet.count = 1;
    d.fleet.mode = a->def.mode;
    d.fleet.workers = a->def.mode == ENG_MODE_SERIAL ? 0 : a->def.workers;
    d.fleet.pin = a->def.pin;
    /* The world bounds the vehicle: the free surface, the pool's walls and
     * floor, or the sea floor under it (world/, as auvsim run flies it). */
    d.fleet.env = a->world.env;
    d.init = *init;
    d.init_cmd = *cmd;
    d.time_scale = a->time_scale;
    d.start_paused = a->paused || a->hold;
    d.rt_priority = a->def.rt_priority;
    d.tape = tape;
    d.record_path = record;
    /* The faults struck go on in a sim restarted from the state drawn (and
     * onto its tape); a tape's replay starts with the tape's own. */
    if (!tape) {
        d.init_faults = a->snap.faults;
        d.init_sensor_faults = a->snap.sensor_faults;
    }
    /* A replay ends with its tape: the sim stops there and the UI says so
     * (ui_pump), instead of flying on under PLAY for ever. */
    if (tape) {
        const double end = dyn_tape_duration(tape);
        d.stop_at = end > 0 ? end : 1e-9;
    }
    d.vehicle_name = a->veh.name[0] ? a->veh.name : "NPS AUV II";
    if (a->mission && a->sim) {
        /* A pilot's heap parts (a navigation filter) are shared by the
         * report's copies: never two sims flying it at once. */
        pthread_mutex_lock(&a->lock);
        eng_sim *old = a->sim;
        a->sim = NULL;
        pthread_mutex_unlock(&a->lock);
        eng_sim_destroy(old);
    }
    ui_dis_sim_def(a, &d);
    ui_mission_sim_def(a, &d); /* the pilot, as drawn with the state init */
    eng_error err;
    eng_sim *s = eng_sim_create(&d, &err);
    if (!s) {
        status(a, "sim: %s", err.msg);
        return -1;
    }
    pthread_mutex_lock(&a->lock);
    eng_sim *old = a->sim;
    a->sim = s;
    a->cmd = *cmd;
    a->recording = record != NULL;
    a->playing = tape != NULL;
    a->tape_ended = false;
    a->tape_end_t = tape ? d.stop_at : 0;
    a->def_dt = d.fleet.dt;
    snapshot_from_state(a, init, cmd);
    a->snap.faults = d.init_faults;
    a->snap.sensor_faults = d.init_sensor_faults;
    a->sensor_seen = d.init_sensor_faults.struck;
    pthread_mutex_unlock(&a->lock);
    eng_sim_destroy(old);
    ui_dis_sim_started(a, &d);
    ui_mission_sim_started(a);
    return 0;
}

static void send(ui_app *a, eng_cmd_kind kind, int key, double value)
{
    eng_cmd c = {kind, key, value, -1.0};
    if (a->sim && eng_sim_command(a->sim, &c))
        a->commands_sent++;
    else
        status(a, "command queue full: command dropped");
}

static void set_act(ui_app *a, int act, double v)
{
    const double lim = a->veh.act_max[act];
    if (!isfinite(v))
        return;
    if (ui_mission_flying(a)) {
        status(a, "the autopilot flies the mission: C takes over");
        return;
    }
    v = v > lim ? lim : v < -lim ? -lim : v;
    if (act != DYN_ACT_RPM) /* a fin as a tape carries it (degrees that read back exactly) */
        for (int i = 0; i < 4 && v / DYN_DEG * DYN_DEG != v; i++)
            v = v / DYN_DEG * DYN_DEG;
    a->cmd.act[act] = v;
    send(a, ENG_CMD_ACTUATOR, act, v);
}

static void set_slider(ui_app *a, int key, double v)
{
    if (key == DYN_ACT_COUNT) {
        set_act(a, DYN_ACT_BOW_PORT, v);
        set_act(a, DYN_ACT_BOW_STBD, v);
    } else {
        set_act(a, key, v);
    }
}

static void nudge(ui_app *a, int key, double step)
{
    int act = key == DYN_ACT_COUNT ? DYN_ACT_BOW_PORT : key;
    if (a->playing)
        a->cmd = a->snap.cmd; /* take over from the tape */
    set_slider(a, key, a->cmd.act[act] + step);
}

static void default_record_path(ui_app *a)
{
    time_t t = time(NULL);
    struct tm tm;
    localtime_r(&t, &tm);
    strftime(a->record_path, sizeof a->record_path, "pilot-%Y%m%d-%H%M%S.tape", &tm);
}

/* What an actuator cannot resolve: a fin's first-order lag decays towards
 * zero for ever (3e-156 rad after a while), which means nothing on a
 * servo. Below these the state a recording starts from (its init line) is
 * zero: 1e-6 deg for a fin, 1e-6 rpm for the propeller. */
static void zero_below_resolution(dyn_state *st)
{
    for (int k = 0; k < DYN_ACT_COUNT; k++) {
        const double res = k == DYN_ACT_RPM ? 1e-6 : 1e-6 * DYN_DEG;
        if (fabs(st->act[k]) < res)
            st->act[k] = 0;
    }
}

static void do_record(ui_app *a, bool on)
{
    if (on == a->recording)
        return;
    if (!a->record_path[0])
        default_record_path(a);
    dyn_state from = a->snap.state;
    zero_below_resolution(&from);
    /* Recording: from the state the tape's init line reads back as (an ulp
     * or so away: decimal degrees, Euler angles), so that the flight from
     * here is the tape's replay bit for bit. */
    const int exact = on ? dyn_tape_init_as_read(&from, &from) : 0;
    if (exact < 0) {
        status(a, "out of memory: not recording");
        return;
    }
    if (restart_sim(a, &from, &a->cmd, NULL, on ? a->record_path : NULL) == 0)
        status(a, on ? "recording to %s%s" : "recorded %s%s", a->record_path,
               exact ? " (its init line does not carry this state's every bit: a replay may "
                       "differ in the last bits)"
                     : "");
}

static void do_stop(ui_app *a)
{
    bool was_rec = a->recording;
    if (a->playing)
        a->cmd = a->snap.cmd; /* fly on with the tape's last commands */
    restart_sim(a, &a->snap.state, &a->cmd, NULL, NULL);
    status(a, was_rec ? "recorded %s" : "stopped", a->record_path);
}

static void do_play(ui_app *a)
{
    const char *path = a->tape_path[0] ? a->tape_path : a->record_path;
    if (a->mission) {
        /* The tape's commands would fight the autopilot's. */
        status(a, "a mission is flying: play its tape in a window of its own (pilot --tape F)");
        return;
    }
    if (!path[0]) {
        status(a, "no tape to play: set the tape path in the recorder");
        return;
    }
    if (a->recording)
        do_stop(a);
    dyn_tape fresh;
    dyn_error err;
    if (dyn_tape_load(path, &fresh, &err) != 0) {
        status(a, "%s", err.msg);
        return; /* what flies, flies on (a replay, with its tape) */
    }
    if (a->playing) {
        /* A replay's sim reads a->tape as it steps: stopped before the
         * tape it reads is freed. */
        eng_sim *old = a->sim;
        a->sim = NULL;
        a->playing = false;
        eng_sim_destroy(old);
    }
    if (a->have_tape)
        dyn_tape_free(&a->tape);
    a->tape = fresh;
    a->have_tape = true;
    a->paused = false; /* Play plays, also after a replay ended paused */
    if (restart_sim(a, &a->tape.init, &a->tape.init_cmd, &a->tape, NULL) == 0) {
        if (a->ren)
            ren_trail_clear(a->ren);
        status(a, "playing %s at x%g", path, a->time_scale);
    } else if (!a->sim) {
        /* The replay stopped above: fly on from where it was (its message kept). */
        char why[sizeof a->status];
        memcpy(why, a->status, sizeof why);
        restart_sim(a, &a->snap.state, &a->snap.cmd, NULL, NULL);
        memcpy(a->status, why, sizeof why);
    }
}

static void set_param(ui_app *a, int id, double v)
{
    dyn_vehicle copy = a->veh;
    dyn_error err;
    if (dyn_vehicle_set(&copy, dyn_param_name((dyn_param_id)id), v, &err) != 0) {
        status(a, "refused: %s", err.msg);
        return;
    }
    a->veh = copy;
    send(a, ENG_CMD_SET_PARAM, id, v);
    status(a, "%s = %g sent", dyn_param_name((dyn_param_id)id), v);
}

static void vehicle_save(ui_app *a, const char *path)
{
    dyn_error err;
    if (dyn_vehicle_save(a->doc, &a->veh, path, &err) != 0) {
        status(a, "%s", err.msg);
        return;
    }
    /* The file the user chose is the vehicle's file from now on: the rows
     * show it and the next Save to offers it. */
    snprintf(a->vehicle_path, sizeof a->vehicle_path, "%s", path);
    status(a, "vehicle saved to %s", path);
}

static void vehicle_load(ui_app *a, const char *path)
{
    dyn_vehicle v;
    dyn_vehicle_doc *doc = NULL;
    dyn_error err;
    if (dyn_vehicle_load(path, &v, &doc, &err) != 0) {
        status(a, "%s", err.msg);
        return;
    }
    int changed = 0;
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        if (v.p[i] != a->veh.p[i]) {
            send(a, ENG_CMD_SET_PARAM, i, v.p[i]);
            changed++;
        }
    dyn_vehicle_doc_free(a->doc);
    a->doc = doc;
    a->veh = v;
    snprintf(a->vehicle_path, sizeof a->vehicle_path, "%s", path);
    status(a, "loaded %s: %d parameters sent", path, changed);
}

static void terrain_apply(ui_app *a)
{
    ter_vtra_params *p = &a->tset.vtra;
    if (p->horizon < 16)
        p->horizon = 16;
    if (p->horizon > 1024)
        p->horizon = 1024;
    if (p->levels < 1)
        p->levels = 1;
    if (p->max_res < 1)
        p->max_res = 1;
    /* r0 = horizon / (M 2^(L-1)) must stay >= 2. */
    while (p->levels > 1 && p->horizon / (p->max_res << (p->levels - 1)) < 2)
        p->levels--;
    while (p->max_res > 1 && p->horizon / (p->max_res << (p->levels - 1)) < 2)
        p->max_res /= 2;
    if (a->terrain) {
        /* The culling test assumes a camera looking ahead, not straight
         * down: the satellite view draws the whole mesh. */
        eng_terrain_settings eff = a->tset;
        eff.cull = eff.cull && a->view != REN_VIEW_SATELLITE;
        eng_terrain_set_settings(a->terrain, &eff);
    }
}

/* V and the Vsync box: ask for the other state. The box shows what the
 * driver has: where there is no window (headless) nothing changes, and the
 * render thread puts the box back when the driver refuses. */
static void toggle_vsync(ui_app *a)
{
    if (!a->plat || !ui_platform_has_window(a->plat)) {
        status(a, "vsync: no window (headless drawing does not wait for a display)");
        return;
    }
    a->vsync = !a->vsync;
    a->vsync_wanted = a->vsync;
}

static void set_view(ui_app *a, ren_view v)
{
    if (v == REN_VIEW_DETACHED) {
        /* Stay where the orbit camera was: from the cockpit (or above in
         * the satellite view) the last eye is inside the hull or far up. */
        a->detached_eye = a->last_eye;
        a->have_detached = a->view == REN_VIEW_ORBIT || a->view == REN_VIEW_DETACHED;
    }
    const bool was_sat = a->view == REN_VIEW_SATELLITE;
    a->view = v;
    if (was_sat != (v == REN_VIEW_SATELLITE))
        terrain_apply(a);
}

/* A row acted on: dir -1/+1 for adjust and nudges, 0 to activate; frac for
 * a slider position from the mouse (NAN when not). Main thread, lock held. */
void ui_act(ui_app *a, ui_panel_id p, const ui_row *row, int dir, double frac)
{
    (void)p;
    switch (row->kind) {
    case UI_ROW_SLIDER: {
        int act = row->key == DYN_ACT_COUNT ? DYN_ACT_BOW_PORT : row->key;
        if (isfinite(frac)) {
            if (a->playing)
                a->cmd = a->snap.cmd; /* take over from the tape */
            set_slider(a, row->key, ui_slider_value_of(a, row->key, frac));
        } else if (dir) {
            /* Left / Right move the knob that way (the rudder's runs
             * starboard to the right: a negative rudder). */
            const double step = act == DYN_ACT_RPM ? 50.0 : 2.0 * DYN_DEG;
            nudge(a, row->key, (row->key == DYN_ACT_RUDDER ? -dir : dir) * step);
        }
        break;
    }
    case UI_ROW_PARAM:
    case UI_ROW_PATH:
        a->editing = true;
        a->edit_panel = p;
        for (int i = 0;; i++) {
            static ui_row rows[UI_MAX_ROWS];
            int n = ui_panel_rows(a, p, rows);
            if (i >= n)
                break;
            if (rows[i].kind == row->kind && rows[i].key == row->key) {
                a->edit_row = i;
                break;
            }
        }
        if (row->kind == UI_ROW_PARAM)
            snprintf(a->edit_buf, sizeof a->edit_buf, "%s", row->value);
        else
            snprintf(a->edit_buf, sizeof a->edit_buf, "%s",
                     row->key == UI_ACT_TAPE_FILE       ? (a->tape_path[0] ? a->tape_path : a->record_path)
                     : row->key == UI_ACT_RECORD + 1000 ? a->record_path
                                                        : a->vehicle_path);
        if (a->plat)
            ui_platform_text_input(a->plat, true);
        break;
    case UI_ROW_HEADER:
        break;
    default: {
        const int k = row->key;
        if (k >= UI_ACT_SHOW_PANEL && k < UI_ACT_SHOW_PANEL + UI_PANEL_COUNT) {
            ui_show_panel(a, k - UI_ACT_SHOW_PANEL, !a->panel[k - UI_ACT_SHOW_PANEL].visible);
            break;
        }
        switch (k) {
        case UI_ACT_HELP: a->help = !a->help; break;
        case UI_ACT_VIEW:
            set_view(a, (ren_view)((a->view + (dir < 0 ? REN_VIEW_COUNT - 1 : 1)) % REN_VIEW_COUNT));
            break;
        case UI_ACT_PAUSE:
            a->paused = !a->paused;
            send(a, ENG_CMD_PAUSE, 0, a->paused);
            break;
        case UI_ACT_QUIT: a->quit = true; break;
        case UI_ACT_CENTRE:
            for (int i = 0; i < DYN_ACT_RPM; i++)
                set_act(a, i, 0);
            break;
        case UI_ACT_ALL_STOP: set_act(a, DYN_ACT_RPM, 0); break;
        case UI_ACT_RECORD: do_record(a, !a->recording); break;
        case UI_ACT_PLAY: do_play(a); break;
        case UI_ACT_STOP: do_stop(a); break;
        case UI_ACT_TAPE_SPEED: {
            double s = a->time_scale * (dir < 0 ? 0.5 : 2.0);
            if (s < 0.125)
                s = 0.125;
            if (s > 64)
                s = 64;
            a->time_scale = s;
            send(a, ENG_CMD_TIME_SCALE, 0, s);
            break;
        }
        case UI_ACT_HORIZON:
            a->tset.vtra.horizon = dir < 0 ? a->tset.vtra.horizon / 2 : a->tset.vtra.horizon * 2;
            terrain_apply(a);
            break;
        case UI_ACT_LEVELS:
            a->tset.vtra.levels += dir < 0 ? -1 : 1;
            if (a->tset.vtra.levels > 8)
                a->tset.vtra.levels = 8;
            terrain_apply(a);
            break;
        case UI_ACT_FINEST:
            a->tset.vtra.max_res = dir < 0 ? a->tset.vtra.max_res / 2 : a->tset.vtra.max_res * 2;
            if (a->tset.vtra.max_res > 16)
                a->tset.vtra.max_res = 16;
            terrain_apply(a);
            break;
        case UI_ACT_GRID: a->wire = !a->wire; break;
        case UI_ACT_CULL: a->tset.cull = !a->tset.cull; terrain_apply(a); break;
        case UI_ACT_COLOUR: a->plain = !a->plain; break;
        case UI_ACT_AUTO: a->tset.auto_res = !a->tset.auto_res; terrain_apply(a); break;
        case UI_ACT_MORPH: a->tset.vtra.morph = !a->tset.vtra.morph; terrain_apply(a); break;
        case UI_ACT_TRAIL: a->trail = !a->trail; break;
        case UI_ACT_FX + REN_FX_SUN: case UI_ACT_FX + REN_FX_SLOPE:
        case UI_ACT_FX + REN_FX_CONTOURS: case UI_ACT_FX + REN_FX_DETAIL:
        case UI_ACT_FX + REN_FX_SNOW: case UI_ACT_FX + REN_FX_ABSORB:
        case UI_ACT_FX + REN_FX_CAUSTICS: case UI_ACT_FX + REN_FX_SURFACE:
        case UI_ACT_FX + REN_FX_LOD: a->fx ^= 1u << (row->key - UI_ACT_FX); break;
        case UI_ACT_VSYNC: toggle_vsync(a); break;
        case UI_ACT_LOOP: a->loop = !a->loop; break;
        case UI_ACT_AUTOPILOT: ui_mission_set_manual(a, ui_mission_flying(a)); break;
        default: break;
        }
    }
    }
}

static void edit_commit(ui_app *a)
{
    static ui_row rows[UI_MAX_ROWS];
    int n = ui_panel_rows(a, (ui_panel_id)a->edit_panel, rows);
    a->editing = false;
    if (a->plat)
        ui_platform_text_input(a->plat, false);
    if (a->edit_row < 0 || a->edit_row >= n)
        return;
    const ui_row *row = &rows[a->edit_row];
    if (row->kind == UI_ROW_PARAM) {
        char *end;
        double v = strtod(a->edit_buf, &end);
        if (end == a->edit_buf || *end || !isfinite(v)) {
            status(a, "'%s' is not a number", a->edit_buf);
            return;
        }
        set_param(a, row->key, v);
    } else if (row->key == UI_ACT_TAPE_FILE) {
        const size_t len = strlen(a->edit_buf);
        if (len >= sizeof a->tape_path) { /* a path too long is refused, not cut */
            status(a, "tape path longer than %zu characters", sizeof a->tape_path - 1);
            return;
        }
        memcpy(a->tape_path, a->edit_buf, len + 1);
        status(a, "tape %s: press Play", a->tape_path);
    } else if (row->key == UI_ACT_RECORD + 1000) {
        const size_t len = strlen(a->edit_buf);
        if (len >= sizeof a->record_path) {
            status(a, "record path longer than %zu characters", sizeof a->record_path - 1);
            return;
        }
        memcpy(a->record_path, a->edit_buf, len + 1);
    } else if (row->key == UI_ACT_SAVE_VEHICLE) {
        vehicle_save(a, a->edit_buf);
    } else if (row->key == UI_ACT_LOAD_VEHICLE) {
        vehicle_load(a, a->edit_buf);
    }
}

/* ------------------------------------------------------------ create */

static void hist_push(ui_hist *h, float v)
{
    h->v[h->head] = v;
    h->head = (h->head + 1) % UI_HIST;
}

static void hist_init(ui_hist *h)
{
    for (int i = 0; i < UI_HIST; i++)
        h->v[i] = NAN;
    h->head = 0;
}

static int ren_setup(ui_app *a, char *err, size_t n)
{
    ren_def rd = ren_default_def();
    rd.width = a->width;
    rd.height = a->height;
    rd.font_px = ui_px(a, rd.font_px);
    rd.backend = a->plat && ui_platform_has_window(a->plat) ? REN_BACKEND_CURRENT : REN_BACKEND_HEADLESS;
    if (rd.backend == REN_BACKEND_CURRENT && ui_platform_make_current(a->plat) != 0) {
        snprintf(err, n, "cannot make the window's GL context current");
        return -1;
    }
    if (rd.backend == REN_BACKEND_CURRENT) {
        ui_platform_drawable_size(a->plat, &rd.width, &rd.height);
        /* The box shows what the driver has, whatever was asked. */
        ui_platform_set_vsync(a->plat, a->vsync);
        const bool now_on = ui_platform_vsync_on(a->plat);
        pthread_mutex_lock(&a->lock);
        a->vsync = a->vsync_applied = now_on;
        pthread_mutex_unlock(&a->lock);
    }
    ren_error re;
    ren_ctx *r = ren_create(&rd, &re);
    if (!r) {
        snprintf(err, n, "%s", re.msg);
        return -1;
    }
    ren_vehicle_set(r, &a->veh);
    snprintf(a->ren_info, sizeof a->ren_info, "%s", ren_info(r));
    pthread_mutex_lock(&a->lock);
    a->ren = r;
    a->line_h = ren_text_height(r);
    a->width = rd.width;
    a->height = rd.height;
    ui_layout(a); /* with the font's real line height */
    pthread_mutex_unlock(&a->lock);
    return 0;
}

/* A vehicle file that leaves names out flies with them at their defaults:
 * said once on stderr and in the status line, as auvsim run says it. */
static void warn_defaulted(ui_app *a)
{
    char names[1024];
    const int n = a->doc ? dyn_vehicle_doc_defaulted(a->doc, names, sizeof names) : 0;
    if (n <= 0)
        return;
    fprintf(stderr, "%s: warning: %d name%s not in the file, left at %s default%s: %s\n",
            a->vehicle_path, n, n == 1 ? "" : "s", n == 1 ? "its" : "their", n == 1 ? "" : "s",
            names);
    status(a, "warning: %d name%s left at default: %s", n, n == 1 ? "" : "s", names);
}

/* Which panels start shown: --panels, else master, controls,
 * performance and frames. */
static void default_panels(ui_app *a)
{
    for (int i = 0; i < UI_PANEL_COUNT; i++)
        a->panel[i].visible = a->def.panels ? (a->def.panels >> i) & 1u
                                            : i == UI_PANEL_MASTER || i == UI_PANEL_CONTROLS ||
                                                  i == UI_PANEL_PERFORMANCE || i == UI_PANEL_FRAMES ||
                                                  (i == UI_PANEL_DIS && a->dis != NULL) ||
                                                  (i == UI_PANEL_MISSION && a->mission != NULL);
    ui_layout(a);
}

ui_app *ui_create(const ui_def *def, char *err, size_t err_size)
{
    if (!def || def->cookie != UI_DEF_COOKIE) {
        snprintf(err, err_size, "ui_create: def not from ui_default_def()");
        return NULL;
    }
    ui_app *a = calloc(1, sizeof *a);
    if (!a) {
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    a->def = *def;
    /* Recursive: an event handler (lock held) may restart the sim, which
     * swaps the sim pointer under the same lock. */
    pthread_mutexattr_t ma;
    pthread_mutexattr_init(&ma);
    pthread_mutexattr_settype(&ma, PTHREAD_MUTEX_RECURSIVE);
    pthread_mutex_init(&a->lock, &ma);
    pthread_mutexattr_destroy(&ma);
    atomic_init(&a->render_done, false);
    a->width = def->width > 0 ? def->width : 1280;
    a->height = def->height > 0 ? def->height : 720;
    a->scale = def->ui_scale > 0 ? def->ui_scale : 1.0;
    a->line_h = ui_px(a, 17);
    a->loop = def->loop;
    a->hold = true; /* until the first frame is drawn (ui_pump) */
    for (int i = 0; i < UI_PANEL_COUNT; i++)
        a->zorder[i] = i;
    a->focus = -1;
    a->drag_panel = -1;
    a->drag_slider_panel = -1;
    a->view = def->view < REN_VIEW_COUNT ? def->view : REN_VIEW_ORBIT;
    a->orbit = ren_orbit_default();
    a->time_scale = def->time_scale > 0 ? def->time_scale : 1.0;
    a->trail = true;
    a->vsync = a->vsync_wanted = def->vsync;
    a->fullscreen = def->fullscreen;
    a->help = def->help;
    a->wire = def->grid;
    a->fx = def->effects & REN_FX_ALL;
    hist_init(&a->h_dt);
    hist_init(&a->h_fps);
    for (int i = 0; i < 6; i++) {
        hist_init(&a->h_vel[i]);
        hist_init(&a->h_acc[i]);
    }
    hist_init(&a->h_depth);
    hist_init(&a->h_floor);
    /* The vehicle. */
    dyn_error de;
    int rc;
    if (def->vehicle_path) {
        rc = dyn_vehicle_load(def->vehicle_path, &a->veh, &a->doc, &de);
        snprintf(a->vehicle_path, sizeof a->vehicle_path, "%s", def->vehicle_path);
    } else {
        size_t len;
        const char *text = dyn_default_vehicle_text(&len);
        rc = dyn_vehicle_parse(text, len, DYN_DEFAULT_VEHICLE_NAME, &a->veh, &a->doc, &de);
        snprintf(a->vehicle_path, sizeof a->vehicle_path, "nps_auv2-edited.h");
    }
    if (rc != 0) {
        snprintf(err, err_size, "%s", de.msg);
        ui_destroy(a);
        return NULL;
    }
    warn_defaulted(a);
    /* The world. */
    const char *world = def->world ? def->world : "bay";
    dyn_state init = dyn_state_zero();
    dyn_command cmd;
    memset(&cmd, 0, sizeof cmd);
    wld_options wo = {.bay_posts = def->bay_posts};
    char wmsg[512];
    if (wld_open(&a->world, world, &a->veh, &wo, wmsg, sizeof wmsg) != 0) {
        snprintf(err, err_size, "%s", wmsg);
        ui_destroy(a);
        return NULL;
    }
    if (a->world.warning[0]) {
        fprintf(stderr, "%s\n", a->world.warning);
        status(a, "%s", a->world.warning);
    }
    a->pool = a->world.kind == WLD_POOL;
    if (a->pool) {
        init.pos[0] = -REN_POOL_LENGTH_M / 2 + 6;
        init.pos[2] = 1.2;
        init.nu[0] = 0.5;
        cmd.act[DYN_ACT_RPM] = init.act[DYN_ACT_RPM] = 400;
        a->orbit.dist = 9;
        a->orbit.lat = 5 * DYN_DEG; /* under the surface: the pool is 2.4 m deep */
    } else if (a->world.has_grid) {
        a->have_grid = true;
        double fl = wld_depth(&a->world, 0, 0);
        init.pos[2] = isfinite(fl) && fl > 4 ? (fl - 20 > fl * 0.5 ? fl - 20 : fl * 0.5) : 2;
        init.nu[0] = 1.5;
        cmd.act[DYN_ACT_RPM] = init.act[DYN_ACT_RPM] = 1200;
        eng_terrain_def td = eng_terrain_default_def();
        td.grid = &a->world.grid;
        td.pager = a->world.pager; /* bay, tiles:DIR: the mesh on the pager's windows */
        td.pin = def->pin;
        td.settings.auto_res = def->auto_res;
        a->auto_target_ms = td.auto_params.target_ms;
        a->tset = td.settings;
        eng_error ee;
        a->terrain = eng_terrain_create(&td, &ee);
        if (!a->terrain) {
            snprintf(err, err_size, "terrain thread: %s", ee.msg);
            ui_destroy(a);
            return NULL;
        }
        if (def->start && start_at(a, def, &init, err, err_size) != 0) {
            ui_destroy(a);
            return NULL;
        }
    } else { /* open or sea: no floor; start at 20 m as over the bay */
        init.pos[2] = 20;
        init.nu[0] = 1.5;
        cmd.act[DYN_ACT_RPM] = init.act[DYN_ACT_RPM] = 1200;
    }
    if (ui_mission_create(a, &init, &cmd, err, err_size) != 0) {
        ui_destroy(a);
        return NULL;
    }
    if (def->tape_path) {
        dyn_error te2;
        if (dyn_tape_load(def->tape_path, &a->tape, &te2) != 0) {
            snprintf(err, err_size, "%s", te2.msg);
            ui_destroy(a);
            return NULL;
        }
        a->have_tape = true;
        snprintf(a->tape_path, sizeof a->tape_path, "%s", def->tape_path);
        init = a->tape.init;
        cmd = a->tape.init_cmd;
    }
    if (def->record_path)
        snprintf(a->record_path, sizeof a->record_path, "%s", def->record_path);
    if (def->dis_on && ui_dis_open(a, err, err_size) != 0) {
        ui_destroy(a);
        return NULL;
    }
    default_panels(a);
    if (restart_sim(a, &init, &cmd, a->have_tape ? &a->tape : NULL, def->record_path) != 0) {
        snprintf(err, err_size, "%s", a->status);
        ui_destroy(a);
        return NULL;
    }
    status(a, "%s", a->have_tape ? "playing the tape" : def->record_path ? "recording" : "ready");
    /* The platform: a window, or events only. */
    a->plat = ui_platform_create(a->width, a->height, def->window, def->fullscreen, err, err_size);
    if (!a->plat) {
        ui_destroy(a);
        return NULL;
    }
    if (ui_platform_has_window(a->plat)) {
        ui_platform_drawable_size(a->plat, &a->width, &a->height);
        /* High-DPI: a drawable larger than the window's points. */
        if (!(def->ui_scale > 0)) {
            a->scale = ui_platform_pixel_ratio(a->plat);
            a->line_h = ui_px(a, 17);
        }
    }
    ui_layout(a);
    if (a->view == REN_VIEW_SATELLITE)
        terrain_apply(a);
    if (!def->threaded && ren_setup(a, err, err_size) != 0) {
        ui_destroy(a);
        return NULL;
    }
    return a;
}

void ui_destroy(ui_app *a)
{
    if (!a)
        return;
    eng_render_destroy(a->rthread);
    eng_sim_destroy(a->sim);
    ui_dis_close(a); /* after the sim: its hook publishes */
    ui_mission_destroy(a); /* after the sim: its controller */
    eng_terrain_destroy(a->terrain);
    if (a->ren) {
        if (a->plat && ui_platform_has_window(a->plat))
            ui_platform_make_current(a->plat);
        ren_destroy(a->ren);
    }
    ui_platform_destroy(a->plat);
    wld_close(&a->world);
    if (a->have_tape)
        dyn_tape_free(&a->tape);
    dyn_vehicle_doc_free(a->doc);
    pthread_mutex_destroy(&a->lock);
    free(a);
}

/* ------------------------------------------------------------ events */

static bool in_rect(int x, int y, int rx, int ry, int rw, int rh)
{
    return x >= rx && x < rx + rw && y >= ry && y < ry + rh;
}

/* The panel under (x, y), topmost (drawn last) first; -1 when none. */
static int panel_at(const ui_app *a, int x, int y, int *row_out, ui_row *rows, int *nrows)
{
    for (int z = UI_PANEL_COUNT - 1; z >= 0; z--) {
        const int i = a->zorder[z];
        const ui_panel *p = &a->panel[i];
        if (!p->visible)
            continue;
        int n = ui_panel_rows(a, (ui_panel_id)i, rows);
        int h = ui_panel_height(a, (ui_panel_id)i, n);
        if (!in_rect(x, y, p->x, p->y, p->w, h))
            continue;
        *nrows = n;
        int ry = y - p->y - ui_title_h(a);
        int shown = ui_panel_rows_shown(a, (ui_panel_id)i, n);
        *row_out = -2; /* title */
        if (ry >= 0) {
            int k = ry / ui_row_h(a);
            int first = i == UI_PANEL_COEFFICIENTS ? p->scroll : 0;
            *row_out = k < shown && first + k < n ? first + k : -1;
        }
        return i;
    }
    return -1;
}

static double slider_frac(const ui_app *a, int panel, int x)
{
    float sx, sw;
    ui_slider_span(a, panel, &sx, &sw);
    double f = (x - sx) / sw;
    return f < 0 ? 0 : f > 1 ? 1 : f;
}

static void focus_next(ui_app *a)
{
    static ui_row rows[UI_MAX_ROWS];
    for (int k = 1; k <= UI_PANEL_COUNT + 1; k++) {
        int i = a->focus + k;
        if (i >= UI_PANEL_COUNT) {
            a->focus = -1; /* back to flying */
            return;
        }
        if (a->panel[i].visible && ui_panel_rows(a, (ui_panel_id)i, rows) > 0) {
            a->focus = i;
            return;
        }
    }
    a->focus = -1;
}

static bool focused_key(ui_app *a, int key)
{
    static ui_row rows[UI_MAX_ROWS];
    ui_panel *p = &a->panel[a->focus];
    int n = ui_panel_rows(a, (ui_panel_id)a->focus, rows);
    if (n == 0)
        return false;
    if (p->sel >= n)
        p->sel = n - 1;
    int step = key == UI_KEY_UP || key == UI_KEY_PAGEUP ? -1 : 1;
    switch (key) {
    case UI_KEY_UP:
    case UI_KEY_DOWN:
    case UI_KEY_PAGEUP:
    case UI_KEY_PAGEDOWN: {
        int jump = (key == UI_KEY_PAGEUP || key == UI_KEY_PAGEDOWN) ? 10 : 1;
        for (int j = 0; j < jump; j++) {
            int s = p->sel;
            do
                s += step;
            while (s >= 0 && s < n && rows[s].kind == UI_ROW_HEADER);
            if (s >= 0 && s < n)
                p->sel = s;
        }
        int shown = ui_panel_rows_shown(a, (ui_panel_id)a->focus, n);
        if (p->sel < p->scroll)
            p->scroll = p->sel;
        if (p->sel >= p->scroll + shown)
            p->scroll = p->sel - shown + 1;
        return true;
    }
    case UI_KEY_LEFT:
    case UI_KEY_RIGHT:
        ui_act(a, (ui_panel_id)a->focus, &rows[p->sel], key == UI_KEY_LEFT ? -1 : 1, NAN);
        return true;
    case UI_KEY_RETURN:
    case ' ':
        ui_act(a, (ui_panel_id)a->focus, &rows[p->sel], 0, NAN);
        return true;
    case UI_KEY_ESCAPE:
        a->focus = -1;
        return true;
    default:
        return false;
    }
}

/* The orbit distance: never inside the hull (half its length and a
 * margin), never beyond what the world holds (the pool's diagonal). */
static double hull_radius(const ui_app *a)
{
    const dyn_vehicle *v = &a->veh;
    double r = 0.5 * (v->station_x[v->station_count - 1] - v->station_x[0]);
    return (r > 0.5 ? r : 0.5) + 0.5;
}

static void clamp_orbit(ui_app *a)
{
    const double lo = hull_radius(a) + 0.2;
    const double hi = a->pool ? 0.5 * hypot(REN_POOL_LENGTH_M, REN_POOL_WIDTH_M) : 5000;
    a->orbit.dist = a->orbit.dist < lo ? lo : a->orbit.dist > hi ? hi : a->orbit.dist;
}

/* F11: ask for full screen (or back), then follow the size the window has
 * after the request: without a window manager nothing changes, and the
 * window is drawn at the size it really has. */
static void toggle_fullscreen(ui_app *a)
{
    if (!a->plat || !ui_platform_has_window(a->plat)) {
        status(a, "full screen: no window (headless)");
        return;
    }
    int w = a->width, h = a->height;
    const bool got = ui_platform_set_fullscreen(a->plat, !a->fullscreen, &w, &h);
    if (got)
        a->fullscreen = !a->fullscreen;
    else
        status(a, "full screen refused (no window manager?): the window stays %d x %d", w, h);
    if (w > 0 && h > 0 && (w != a->width || h != a->height)) {
        a->width = w;
        a->height = h;
        ui_layout(a);
    }
}

static void key(ui_app *a, int k, int mods)
{
    const double fine = (mods & UI_MOD_SHIFT) ? 5 : 1;
    if (a->editing) {
        size_t len = strlen(a->edit_buf);
        if (k == UI_KEY_RETURN)
            edit_commit(a);
        else if (k == UI_KEY_ESCAPE) {
            a->editing = false;
            if (a->plat)
                ui_platform_text_input(a->plat, false);
        } else if (k == UI_KEY_BACKSPACE && len > 0)
            a->edit_buf[len - 1] = '\0';
        return; /* printable characters come as UI_EV_TEXT */
    }
    if (ui_faults_key(a, k)) /* F, then a digit: a fault (ui_faults.c) */
        return;
    if (a->focus >= 0 && focused_key(a, k))
        return;
    switch (k) {
    case UI_KEY_ESCAPE:
        if (a->help)
            a->help = false;
        else
            a->quit = true;
        break;
    case UI_KEY_LEFT: nudge(a, DYN_ACT_RUDDER, 2 * DYN_DEG * fine); break;
    case UI_KEY_RIGHT: nudge(a, DYN_ACT_RUDDER, -2 * DYN_DEG * fine); break;
    case UI_KEY_UP: nudge(a, DYN_ACT_STERN, 2 * DYN_DEG * fine); break;
    case UI_KEY_DOWN: nudge(a, DYN_ACT_STERN, -2 * DYN_DEG * fine); break;
    case UI_KEY_PAGEUP: nudge(a, DYN_ACT_COUNT, 2 * DYN_DEG * fine); break;
    case UI_KEY_PAGEDOWN: nudge(a, DYN_ACT_COUNT, -2 * DYN_DEG * fine); break;
    /* The propeller by the key's symbol: '+' is Shift+= on many layouts,
     * so Shift must not make it a coarse step. */
    case '+':
    case '=': nudge(a, DYN_ACT_RPM, 50); break;
    case '-':
    case '_': nudge(a, DYN_ACT_RPM, -50); break;
    case UI_KEY_BACKSPACE: set_act(a, DYN_ACT_RPM, 0); break;
    case '0':
        for (int i = 0; i < DYN_ACT_RPM; i++)
            set_act(a, i, 0);
        break;
    case ' ':
        a->paused = !a->paused;
        send(a, ENG_CMD_PAUSE, 0, a->paused);
        break;
    case '.':
        if (a->paused)
            send(a, ENG_CMD_STEP, 0, 0);
        break;
    case '[':
    case ']': {
        ui_row r = {.kind = UI_ROW_ADJUST, .key = UI_ACT_TAPE_SPEED};
        ui_act(a, UI_PANEL_RECORDER, &r, k == '[' ? -1 : 1, NAN);
        break;
    }
    case '1':
    case '2':
    case '3':
    case '4': set_view(a, (ren_view)(k - '1')); break;
    case 'i': a->orbit.lat += 2 * DYN_DEG * fine; break;
    case 'k': a->orbit.lat -= 2 * DYN_DEG * fine; break;
    case 'j': a->orbit.lon -= 3 * DYN_DEG * fine; break;
    case 'l': a->orbit.lon += 3 * DYN_DEG * fine; break;
    case 'u': a->orbit.dist /= 1 + 0.05 * fine; break;
    case 'o': a->orbit.dist *= 1 + 0.05 * fine; break;
    case 'q': a->orbit.twist -= 2 * DYN_DEG * fine; break;
    case 'e': a->orbit.twist += 2 * DYN_DEG * fine; break;
    case 'h':
    case UI_KEY_F1: a->help = !a->help; break;
    case UI_KEY_TAB: focus_next(a); break;
    case 'r': do_record(a, !a->recording); break;
    case 'p': do_play(a); break;
    case 'x': do_stop(a); break;
    case 'g': a->wire = !a->wire; break;
    case 't': a->trail = !a->trail; break;
    case 'v': toggle_vsync(a); break;
    case 'c': ui_mission_set_manual(a, true); break;
    case 'a': ui_mission_set_manual(a, false); break;
    case 'm': ui_show_panel(a, UI_PANEL_MISSION, !a->panel[UI_PANEL_MISSION].visible); break;
    case 's': ui_show_panel(a, UI_PANEL_SENSORS, !a->panel[UI_PANEL_SENSORS].visible); break;
    case UI_KEY_F1 + 10: toggle_fullscreen(a); break;
    case UI_KEY_F12: ui_show_panel(a, UI_PANEL_ENGINE, !a->panel[UI_PANEL_ENGINE].visible); break;
    default:
        if (k >= UI_KEY_F1 + 1 && k <= UI_KEY_F1 + 9) {
            int p = k - UI_KEY_F1; /* F2 -> panel 1 (controls) */
            ui_show_panel(a, p, !a->panel[p].visible);
        }
        break;
    }
    if (a->orbit.lat > 89 * DYN_DEG)
        a->orbit.lat = 89 * DYN_DEG;
    if (a->orbit.lat < -89 * DYN_DEG)
        a->orbit.lat = -89 * DYN_DEG;
    clamp_orbit(a);
}

void ui_handle_event(ui_app *a, const ui_event *e)
{
    static ui_row rows[UI_MAX_ROWS];
    pthread_mutex_lock(&a->lock);
    switch (e->kind) {
    case UI_EV_QUIT: a->quit = true; break;
    case UI_EV_KEY: key(a, e->key, e->mods); break;
    case UI_EV_TEXT:
        if (a->editing) {
            size_t len = strlen(a->edit_buf), add = strlen(e->text);
            if (len + add < sizeof a->edit_buf)
                memcpy(a->edit_buf + len, e->text, add + 1);
        }
        break;
    case UI_EV_MOUSE_DOWN: {
        int row, n;
        int p = panel_at(a, e->x, e->y, &row, rows, &n);
        if (p < 0) {
            a->orbit_drag = true;
            break;
        }
        if (a->editing && !(p == a->edit_panel && row == a->edit_row))
            a->editing = false;
        ui_raise(a, p);
        if (row == -2) {
            if (e->x >= a->panel[p].x + a->panel[p].w - 18)
                a->panel[p].visible = false;
            else {
                a->drag_panel = p;
                a->drag_dx = e->x - a->panel[p].x;
                a->drag_dy = e->y - a->panel[p].y;
            }
        } else if (row >= 0) {
            a->panel[p].sel = row;
            const ui_row *r = &rows[row];
            if (r->kind == UI_ROW_SLIDER) {
                a->drag_slider_panel = p;
                a->drag_slider_row = row;
                ui_act(a, (ui_panel_id)p, r, 0, slider_frac(a, p, e->x));
            } else if (r->kind == UI_ROW_ADJUST) {
                ui_act(a, (ui_panel_id)p, r, e->x < a->panel[p].x + a->panel[p].w / 2 ? -1 : 1, NAN);
            } else {
                ui_act(a, (ui_panel_id)p, r, 0, NAN);
            }
        }
        break;
    }
    case UI_EV_MOUSE_UP:
        a->drag_panel = -1;
        a->drag_slider_panel = -1;
        a->orbit_drag = false;
        break;
    case UI_EV_MOUSE_MOVE:
        if (a->drag_panel >= 0) {
            ui_panel *p = &a->panel[a->drag_panel];
            p->x = e->x - a->drag_dx;
            p->y = e->y - a->drag_dy;
            p->moved = true;
            ui_layout_clamp(a, a->drag_panel);
        } else if (a->drag_slider_panel >= 0) {
            int n = ui_panel_rows(a, (ui_panel_id)a->drag_slider_panel, rows);
            if (a->drag_slider_row < n)
                ui_act(a, (ui_panel_id)a->drag_slider_panel, &rows[a->drag_slider_row], 0,
                       slider_frac(a, a->drag_slider_panel, e->x));
        } else if (a->orbit_drag || (e->button & 4)) {
            a->orbit.lon += e->dx * 0.4 * DYN_DEG;
            a->orbit.lat += e->dy * 0.3 * DYN_DEG;
            if (a->orbit.lat > 89 * DYN_DEG)
                a->orbit.lat = 89 * DYN_DEG;
            if (a->orbit.lat < -89 * DYN_DEG)
                a->orbit.lat = -89 * DYN_DEG;
        }
        break;
    case UI_EV_WHEEL: {
        int row, n;
        int p = panel_at(a, e->x, e->y, &row, rows, &n);
        if (p == UI_PANEL_COEFFICIENTS) {
            int shown = ui_panel_rows_shown(a, UI_PANEL_COEFFICIENTS, n);
            ui_panel *pn = &a->panel[p];
            pn->scroll -= (int)e->value * 3;
            if (pn->scroll > n - shown)
                pn->scroll = n - shown;
            if (pn->scroll < 0)
                pn->scroll = 0;
        } else if (p < 0) {
            a->orbit.dist *= e->value > 0 ? 0.9 : 1.1;
            clamp_orbit(a);
        }
        break;
    }
    case UI_EV_RESIZE:
        /* Lay out again for the new size; dragged panels stay inside. */
        if (e->x > 0 && e->y > 0) {
            a->width = e->x;
            a->height = e->y;
            ui_layout(a);
        }
        break;
    case UI_EV_AXIS:
        if (e->key >= 0 && e->key < 6) {
            const float dz = 0.08f;
            float v = fabsf(e->value) < dz ? 0 : e->value;
            a->axis[e->key] = v;
            if (e->key == 0)
                set_act(a, DYN_ACT_RUDDER, -v * a->veh.act_max[DYN_ACT_RUDDER]);
            else if (e->key == 1)
                set_act(a, DYN_ACT_STERN, v * a->veh.act_max[DYN_ACT_STERN]);
            else if (e->key == 3)
                set_slider(a, DYN_ACT_COUNT, -v * a->veh.act_max[DYN_ACT_BOW_PORT]);
            else if (e->key == 4 || e->key == 5)
                set_act(a, DYN_ACT_RPM, (a->axis[5] - a->axis[4]) * a->veh.act_max[DYN_ACT_RPM]);
        }
        break;
    case UI_EV_BUTTON:
        if (e->key == 0)
            key(a, ' ', 0);
        else if (e->key == 1)
            set_view(a, (ren_view)((a->view + 1) % REN_VIEW_COUNT));
        else if (e->key == 2)
            do_record(a, !a->recording);
        else if (e->key == 3)
            do_play(a);
        break;
    default:
        break;
    }
    pthread_mutex_unlock(&a->lock);
}

/* The replay reached its tape's end (the sim stopped there and the render
 * thread drew its last state): stop, paused on that state, and say so; or
 * play it again when the recorder loops. Main thread, lock held. */
static void tape_end(ui_app *a)
{
    const double t = a->snap.t;
    if (a->loop) {
        do_play(a);
        status(a, "tape ended at %.2f s: playing it again (loop)", t);
        return;
    }
    a->cmd = a->snap.cmd;
    a->paused = true;
    restart_sim(a, &a->snap.state, &a->cmd, NULL, NULL);
    status(a, "tape ended at %.2f s: paused (Space flies on, P plays it again)", t);
}

/* What the Engine panel shows of the threads' placement. Main thread. */
static void copy_placements(ui_app *a)
{
    char fl[640] = "", tp[160] = "", rp[160] = "";
    if (a->sim)
        eng_fleet_placement_copy(eng_sim_fleet(a->sim), fl, sizeof fl);
    if (a->terrain)
        eng_terrain_placement(a->terrain, tp, sizeof tp);
    if (a->rthread)
        eng_render_placement(a->rthread, rp, sizeof rp);
    pthread_mutex_lock(&a->lock);
    /* What a thread said stays once it is gone (the report on exit). */
    if (a->sim)
        memcpy(a->place_fleet, fl, sizeof fl);
    if (a->terrain)
        memcpy(a->place_terrain, tp, sizeof tp);
    if (a->rthread)
        memcpy(a->place_render, rp, sizeof rp);
    pthread_mutex_unlock(&a->lock);
}

bool ui_pump(ui_app *a)
{
    ui_event e;
    while (a->plat && ui_platform_poll(a->plat, &e))
        ui_handle_event(a, &e);
    char msg[256];
    while (a->sim && eng_sim_message(a->sim, msg, sizeof msg)) {
        pthread_mutex_lock(&a->lock);
        snprintf(a->status, sizeof a->status, "%s", msg);
        pthread_mutex_unlock(&a->lock);
    }
    pthread_mutex_lock(&a->lock);
    if (a->playing && a->tape_ended)
        tape_end(a);
    if (a->hold && a->drawn_first) {
        /* The first frame is up: the dynamics start now, not while the
         * renderer compiled its shaders (those steps ran late). */
        a->hold = false;
        const eng_cmd go = {ENG_CMD_PAUSE, 0, 0, -1.0}; /* not the pilot's: not counted */
        if (!a->paused && a->sim && !eng_sim_command(a->sim, &go))
            status(a, "command queue full: the sim stays paused (Space starts it)");
    }
    pthread_mutex_unlock(&a->lock);
    copy_placements(a);
    return !a->quit;
}

/* ------------------------------------------------------------ frame */

/* Status-line messages the constraints owe the pilot: the onset of a
 * contact (material, approach speed, penetration) and a command that went
 * beyond its actuator's limit (it saturates there). Under a->lock. */
static void constraint_status(ui_app *a)
{
    const dyn_contact_set *cs = &a->snap.forces.contacts;
    const bool contact = cs->count > 0 && cs->kept > 0;
    if (contact && !a->was_contact) {
        const dyn_contact *c = &cs->c[0];
        snprintf(a->status, sizeof a->status,
                 "contact: %s at %.2f m/s, %.3f m deep (N %.1f E %.1f depth %.1f m)",
                 dyn_material_name((dyn_material)c->material), c->speed, c->depth, c->point[0],
                 c->point[1], c->point[2]);
    }
    a->was_contact = contact;
    for (int k = 0; k < DYN_ACT_COUNT; k++) {
        char msg[160];
        const unsigned bit = 1u << k;
        if (dyn_command_clip_message(&a->veh, k, a->snap.cmd.act[k], msg, sizeof msg)) {
            if (!(a->clip_mask & bit))
                snprintf(a->status, sizeof a->status, "%s", msg);
            a->clip_mask |= bit;
        } else {
            a->clip_mask &= ~bit;
        }
    }
}

/* Where an orbit or detached camera may be: in the pool inside its walls
 * and under a lid 2 m above the deck (the docs promise the pool camera
 * stays in the pool); above the sea floor; outside the hull's bounding
 * sphere (the detached observer is pushed aside by a vehicle passing it). */
void ui_camera_keep(const ui_app *a, ren_pos *e, const double veh[3])
{
    const double margin = 0.3;
    for (int pass = 0; pass < 2; pass++) {
        if (a->pool) {
            const double lx = REN_POOL_LENGTH_M / 2 - margin, ly = REN_POOL_WIDTH_M / 2 - margin;
            e->x = e->x > lx ? lx : e->x < -lx ? -lx : e->x;
            e->y = e->y > ly ? ly : e->y < -ly ? -ly : e->y;
            if (e->z < -2.0)
                e->z = -2.0;
        }
        double fz = ui_floor_depth(a, e->x, e->y);
        if (isfinite(fz) && e->z > fz - margin)
            e->z = fz - margin;
        /* Out of the hull: along the line from the vehicle's centre, or,
         * where the walls or the floor hold it there, sideways. */
        const double rmin = hull_radius(a);
        double d[3] = {e->x - veh[0], e->y - veh[1], e->z - veh[2]};
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (n >= rmin)
            break;
        if (n < 1e-9) {
            d[0] = -1, d[1] = 0, d[2] = 0;
            n = 1;
        }
        if (pass == 1) {
            /* Held in: go up (or down) past the hull instead. */
            e->z = veh[2] + (veh[2] - rmin > (a->pool ? -2.0 : -1e9) ? -rmin : rmin);
            break;
        }
        e->x = veh[0] + d[0] / n * rmin;
        e->y = veh[1] + d[1] / n * rmin;
        e->z = veh[2] + d[2] / n * rmin;
    }
}

int ui_frame(ui_app *a)
{
    if (!a->ren)
        return -1;
    const double t0 = now_s();
    ren_ctx *r = a->ren;
    /* Take the newest snapshot and what the scene needs, under the lock. */
    pthread_mutex_lock(&a->lock);
    bool fresh = false;
    if (a->sim) {
        const eng_snapshot *s = eng_sim_snapshot(a->sim, &fresh);
        if (s) {
            a->snap = *s;
            a->have_snap = true;
            ui_mission_take(a, s);
            /* How old the state drawn is (the one-frame-behind hand-off). */
            if (s->wall_s > 0)
                a->frame_age_ms = (t0 - s->wall_s) * 1e3;
        }
        /* A replay's sim stops at the tape's end: once its last state is
         * here, the main thread ends the replay (ui_pump). */
        if (a->playing && !fresh && eng_sim_finished(a->sim) &&
            a->snap.t >= a->tape_end_t - 1e-6 * a->def_dt)
            a->tape_ended = true;
    }
    if (fresh) {
        constraint_status(a);
        ui_faults_note(a);
    }
    const eng_snapshot snap = a->snap;
    const ren_view view = a->view;
    const ren_orbit orbit = a->orbit;
    const ren_pos det = a->detached_eye;
    const bool have_det = a->have_detached, trail = a->trail, grid = a->wire, plain = a->plain;
    const unsigned fx = a->fx;
    int w = a->width, h = a->height;
    const bool vsync_asked = a->vsync;
    pthread_mutex_unlock(&a->lock);
    if (a->plat && ui_platform_has_window(a->plat) && vsync_asked != a->vsync_applied) {
        /* The swap interval belongs to the context: set it here. When the
         * driver refuses, it keeps what it had, and so does the box. */
        const bool want = vsync_asked;
        const bool ok = ui_platform_set_vsync(a->plat, want);
        const bool now_on = ui_platform_vsync_on(a->plat);
        pthread_mutex_lock(&a->lock);
        a->vsync = a->vsync_applied = now_on;
        if (!ok || now_on != want)
            snprintf(a->status, sizeof a->status, "vsync %s refused by the driver: it is %s",
                     want ? "on" : "off", now_on ? "on" : "off");
        pthread_mutex_unlock(&a->lock);
    }
    int rw, rh;
    ren_size(r, &rw, &rh);
    if (rw != w || rh != h)
        ren_resize(r, w, h);

    ren_scene sc = ren_scene_default();
    memcpy(sc.H, snap.hmatrix, sizeof sc.H);
    memcpy(sc.act, snap.state.act, sizeof sc.act);
    sc.pool = a->pool;
    sc.terrain = a->have_grid;
    sc.terrain_grid = grid;
    sc.terrain_colour = !plain;
    sc.trail = trail;
    sc.effects = fx;
    sc.time_s = snap.t;
    if (a->pool) {
        sc.visibility_m = 60;
        sc.water = ren_rgb(0.20f, 0.45f, 0.55f);
    }
    if (a->have_grid) {
        /* Clearer than real coastal water so that a canyon wall reads from
         * half a kilometre (the fog still hides the far slope). */
        sc.visibility_m = 900;
        sc.ramp_min = 0;
        sc.ramp_max = a->world.grid.emin < -10 ? -a->world.grid.emin : 100;
    }
    double nose = a->veh.station_x[a->veh.station_count - 1] + 0.35;
    double floor = ui_floor_depth(a, snap.state.pos[0], snap.state.pos[1]);
    /* The map's half height: 3 km over the bay, 27 m over the pool; U / O and the wheel zoom it. */
    double sat_alt = orbit.dist * (a->pool ? 3 : 250);
    ren_camera_for_view(view, &orbit, sc.H, have_det ? &det : NULL, nose, sat_alt, &sc.cam);
    if (view == REN_VIEW_DETACHED && !have_det) {
        /* Started detached: stay where the orbit put the observer first. */
        pthread_mutex_lock(&a->lock);
        a->detached_eye = sc.cam.eye;
        a->have_detached = true;
        pthread_mutex_unlock(&a->lock);
    }
    /* Keep the camera in the world in the orbit views: above the floor,
     * inside the pool, out of the hull. */
    if (view == REN_VIEW_ORBIT || view == REN_VIEW_DETACHED) {
        ren_pos e = sc.cam.eye;
        ui_camera_keep(a, &e, snap.state.pos);
        if (e.x != sc.cam.eye.x || e.y != sc.cam.eye.y || e.z != sc.cam.eye.z)
            ren_camera_for_view(REN_VIEW_DETACHED, &orbit, sc.H, &e, nose, sat_alt, &sc.cam);
    }
    /* Propeller angle from the rpm over sim time; the trail. */
    if (snap.t != a->last_t) {
        double dt = snap.t - a->last_t;
        if (dt > 0 && dt < 1)
            a->prop_angle = fmod(a->prop_angle + snap.state.act[DYN_ACT_RPM] / 60.0 * 2 * DYN_PI * dt,
                                 2 * DYN_PI);
        a->last_t = snap.t;
        ren_trail_push(r, (ren_pos){snap.state.pos[0], snap.state.pos[1], snap.state.pos[2]});
    }
    sc.prop_angle = a->prop_angle;
    /* The terrain thread: where we look from, the newest mesh. */
    if (a->terrain) {
        eng_observer o;
        memset(&o, 0, sizeof o);
        o.x = sc.cam.eye.x;
        o.y = sc.cam.eye.y;
        o.z = sc.cam.eye.z;
        ren_camera_heading_pitch(&sc.cam, &o.heading, &o.pitch);
        o.vfov = sc.cam.vfov;
        o.hfov = 2 * atan(tan(sc.cam.vfov / 2) * (double)w / (double)h);
        o.far_dist = sc.cam.far_m;
        o.speed = fabs(snap.state.nu[0]);
        eng_terrain_set_observer(a->terrain, &o);
        if (a->frames_done == 0)
            eng_terrain_wait_current(a->terrain);
        bool mfresh = false;
        const eng_terrain_mesh *m = eng_terrain_acquire(a->terrain, &mfresh);
        int ch, cl;
        eng_terrain_chosen(a->terrain, &ch, &cl);
        /* What the panels show is read by the main thread too: under the lock. */
        pthread_mutex_lock(&a->lock);
        if (m && (mfresh || m->generation != a->mesh_gen)) {
            ren_terrain_upload(r, &m->mesh, m->draw_index, m->draw_tris);
            a->mesh_gen = m->generation;
            a->mesh_tris = m->draw_tris;
            a->mesh_build_ms = m->build_ms;
        }
        a->chosen_h = ch;
        a->chosen_l = cl;
        pthread_mutex_unlock(&a->lock);
    }
    a->last_eye = sc.cam.eye;
    /* History for the strip charts. */
    if (fresh || a->frames_done == 0) {
        for (int i = 0; i < 6; i++) {
            double k = i < 3 ? 1 : 1 / DYN_DEG;
            hist_push(&a->h_vel[i], (float)(snap.state.nu[i] * k));
            hist_push(&a->h_acc[i], (float)(snap.forces.nu_dot[i] * k));
        }
        hist_push(&a->h_depth, (float)snap.state.pos[2]);
        hist_push(&a->h_floor, (float)floor);
    }
    ui_dis_frame(a, &sc); /* other DIS entities, dead-reckoned to now */
    /* Draw. */
    ren_frame_begin(r, &sc);
    ren_draw_scene(r, &sc);
    ren_2d_begin(r);
    pthread_mutex_lock(&a->lock);
    ui_mission_draw_path(a, &sc); /* under the map's vehicle arrow */
    if (view == REN_VIEW_SATELLITE)
        ui_map_draw(a, &sc);
    ui_panels_draw(a);
    pthread_mutex_unlock(&a->lock);
    ren_2d_end(r);
    ren_frame_end(r);
    if (a->plat && ui_platform_has_window(a->plat) && !(a->shot_path && a->frames_done + 1 == a->frames_target))
        ui_platform_swap(a->plat);
    const double t1 = now_s();
    const double ms = a->last_frame_s > 0 ? (t1 - a->last_frame_s) * 1e3 : (t1 - t0) * 1e3;
    a->last_frame_s = t1;
    if (a->terrain)
        eng_terrain_frame_time(a->terrain, ms);
    pthread_mutex_lock(&a->lock);
    a->drawn_first = true;
    a->frame_ms_ema = a->frame_ms_ema > 0 ? 0.9 * a->frame_ms_ema + 0.1 * ms : ms;
    pthread_mutex_unlock(&a->lock);
    hist_push(&a->h_dt, (float)ms);
    hist_push(&a->h_fps, (float)(ms > 0 ? 1000.0 / ms : 0));
    a->frame_ms[a->frames_done % 4096] = ms;
    a->frames_done++;
    return 0;
}

int ui_screenshot(ui_app *a, const char *path, char *err, size_t err_size)
{
    if (!a->ren) {
        snprintf(err, err_size, "no renderer");
        return -1;
    }
    ren_error re;
    if (ren_screenshot(a->ren, path, &re) != 0) {
        snprintf(err, err_size, "%s", re.msg);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ run */

static void rt_start(void *user)
{
    ui_app *a = user;
    char err[512];
    if (ren_setup(a, err, sizeof err) != 0) {
        fprintf(stderr, "auvsim pilot: %s\n", err);
        a->shot_rc = -1;
    }
}

static bool rt_frame(void *user)
{
    ui_app *a = user;
    if (!a->ren || a->quit)
        return false;
    const double t0 = now_s();
    ui_frame(a);
    if (a->frames_target > 0 && a->frames_done >= a->frames_target) {
        if (a->shot_path) {
            char err[512];
            if (ui_screenshot(a, a->shot_path, err, sizeof err) != 0) {
                fprintf(stderr, "auvsim pilot: %s\n", err);
                a->shot_rc = -1;
            }
        }
        return false;
    }
    /* Interactive with vsync on: at most 60 frames a second even where the
     * driver does not wait for the display (Xvfb refuses swap intervals),
     * so the dynamics thread keeps its core. Vsync off: as fast as it goes. */
    if (a->frames_target == 0) {
        double left = 1.0 / 60 - (now_s() - t0);
        if (left > 0.0005 && a->vsync_wanted)
            usleep((useconds_t)(left * 1e6));
    }
    return true;
}

static void rt_stop(void *user)
{
    ui_app *a = user;
    /* The renderer dies on the thread whose context it used. */
    pthread_mutex_lock(&a->lock);
    ren_ctx *r = a->ren;
    a->ren = NULL;
    pthread_mutex_unlock(&a->lock);
    if (r) {
        snprintf(a->ren_info, sizeof a->ren_info, "%s", ren_info(r));
        ren_destroy(r);
    }
    if (a->plat && ui_platform_has_window(a->plat))
        ui_platform_release(a->plat);
    atomic_store(&a->render_done, true);
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

int ui_run(ui_app *a, int frames, const char *screenshot, double *median_ms)
{
    a->frames_target = frames;
    a->shot_path = screenshot;
    a->shot_rc = 0;
    if (a->def.threaded) {
        eng_render_def rd = {rt_start, rt_frame, rt_stop, a, a->def.pin};
        eng_error err;
        a->rthread = eng_render_create(&rd, &err);
        if (!a->rthread) {
            fprintf(stderr, "auvsim pilot: %s\n", err.msg);
            return -1;
        }
        bool reported = !a->def.verbose;
        while (!atomic_load(&a->render_done)) {
            if (!ui_pump(a))
                break;
            if (!reported) {
                char rp[160], tp[160] = "none";
                eng_render_placement(a->rthread, rp, sizeof rp);
                if (a->terrain)
                    eng_terrain_placement(a->terrain, tp, sizeof tp);
                if (strcmp(rp, "starting") != 0 && strcmp(tp, "starting") != 0) {
                    fprintf(stderr, "auvsim pilot: threads: %s; terrain thread: %s; render "
                                    "thread: %s\n",
                            a->sim ? eng_fleet_placement(eng_sim_fleet(a->sim)) : "no sim", tp,
                            rp);
                    reported = true;
                }
            }
            usleep(2000);
        }
        eng_render_destroy(a->rthread);
        a->rthread = NULL;
    } else {
        while (ui_pump(a)) {
            ui_frame(a);
            if (frames > 0 && a->frames_done >= frames)
                break;
        }
        if (screenshot) {
            char err[512];
            if (ui_screenshot(a, screenshot, err, sizeof err) != 0) {
                fprintf(stderr, "auvsim pilot: %s\n", err);
                a->shot_rc = -1;
            }
        }
    }
    if (a->def.verbose) {
        char rep[2048];
        copy_placements(a);
        pthread_mutex_lock(&a->lock);
        ui_engine_report(a, rep, sizeof rep);
        pthread_mutex_unlock(&a->lock);
        fprintf(stderr, "auvsim pilot: engine at exit:\n");
        for (char *line = rep, *nl; *line; line = nl + 1) {
            nl = strchr(line, '\n');
            if (nl)
                *nl = '\0';
            char *tab = strchr(line, '\t');
            if (tab)
                *tab = '\0';
            fprintf(stderr, "  %-15s %s\n", line[0] ? line : "", tab ? tab + 1 : "");
            if (!nl)
                break;
        }
    }
    if (median_ms) {
        /* Skip the first frames (shader compiles, first mesh). */
        int n = a->frames_done < 4096 ? a->frames_done : 4096, skip = n > 10 ? 5 : 0;
        static double tmp[4096];
        int m = 0;
        for (int i = skip; i < n; i++)
            tmp[m++] = a->frame_ms[i];
        qsort(tmp, (size_t)m, sizeof tmp[0], cmp_double);
        *median_ms = m ? tmp[m / 2] : NAN;
    }
    return a->shot_rc;
}

/* ------------------------------------------------------------ accessors */

eng_sim *ui_sim(ui_app *a) { return a->sim; }
const dyn_vehicle *ui_vehicle(const ui_app *a) { return &a->veh; }
ren_ctx *ui_ren(ui_app *a) { return a->ren; }
const char *ui_renderer_info(const ui_app *a) { return a->ren_info[0] ? a->ren_info : "no renderer"; }
const char *ui_recording(const ui_app *a) { return a->recording ? a->record_path : NULL; }
bool ui_quit_requested(const ui_app *a) { return a->quit; }
unsigned long ui_commands_sent(const ui_app *a) { return a->commands_sent; }
const char *ui_status(const ui_app *a) { return a->status; }
const eng_snapshot *ui_snapshot(const ui_app *a) { return &a->snap; }
bool ui_playing(const ui_app *a) { return a->playing; }
bool ui_vsync(const ui_app *a) { return a->vsync; }

void ui_camera_eye(const ui_app *a, double eye[3])
{
    eye[0] = a->last_eye.x;
    eye[1] = a->last_eye.y;
    eye[2] = a->last_eye.z;
}

void ui_size(const ui_app *a, int *width, int *height)
{
    *width = a->width;
    *height = a->height;
}

bool ui_panel_rect(const ui_app *a, ui_panel_id p, int rect[4])
{
    static ui_row rows[UI_MAX_ROWS];
    if (p < 0 || p >= UI_PANEL_COUNT || !a->panel[p].visible)
        return false;
    int n = ui_panel_rows(a, p, rows);
    rect[0] = a->panel[p].x;
    rect[1] = a->panel[p].y;
    rect[2] = a->panel[p].w;
    rect[3] = ui_panel_height(a, p, n);
    return true;
}

bool ui_row_rect(const ui_app *a, ui_panel_id p, int row, int rect[4])
{
    static ui_row rows[UI_MAX_ROWS];
    if (p < 0 || p >= UI_PANEL_COUNT || !a->panel[p].visible)
        return false;
    int n = ui_panel_rows(a, p, rows);
    int first = p == UI_PANEL_COEFFICIENTS ? a->panel[p].scroll : 0;
    int shown = ui_panel_rows_shown(a, p, n);
    if (row < first || row >= first + shown || row >= n)
        return false;
    rect[0] = a->panel[p].x;
    rect[1] = a->panel[p].y + ui_title_h(a) + (row - first) * ui_row_h(a);
    rect[2] = a->panel[p].w;
    rect[3] = ui_row_h(a);
    return true;
}

bool ui_slider_rect(const ui_app *a, ui_panel_id p, int row, int rect[4])
{
    static ui_row rows[UI_MAX_ROWS];
    if (!ui_row_rect(a, p, row, rect) || ui_panel_rows(a, p, rows) <= row ||
        rows[row].kind != UI_ROW_SLIDER)
        return false;
    float sx, sw;
    ui_slider_span(a, p, &sx, &sw);
    rect[0] = (int)lroundf(sx);
    rect[2] = (int)lroundf(sw);
    return true;
}

int ui_panel_at(const ui_app *a, int x, int y)
{
    static ui_row rows[UI_MAX_ROWS];
    int row, n;
    return panel_at(a, x, y, &row, rows, &n);
}

int ui_row_find(const ui_app *a, ui_panel_id p, const char *name)
{
    static ui_row rows[UI_MAX_ROWS];
    int n = ui_panel_rows(a, p, rows);
    for (int i = 0; i < n; i++)
        if (strcmp(rows[i].name, name) == 0)
            return i;
    return -1;
}
