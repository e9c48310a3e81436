/* SPDX-License-Identifier: MIT
 * pilot --mission (issue 11, "Piloting"): the mission flown in the window,
 * headless (EGL), with the window's threads (the sim's dynamics thread and
 * its workers): the same result as `mission run` in every mode, a tape
 * recorded in the window that replays the flight, take-over and hand-back,
 * the Mission panel's content. Runs under TSan (label threads). */
#include "harness.h"
#include "harness_sim.h"
#include "harness_ui.h"
#include "ui.h"
#include "wld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char MISSION[] = "# auvsim mission 1\n"
                              "name window test\n"
                              "start x=0 y=0 z=10 psi=0 u=1.5\n"
                              "current speed=0.2 toward=90\n"
                              "speed 1.5\n"
                              "radius 6\n"
                              "goto x=30 y=0 z=12\n"
                              "goto x=30 y=25 z=10\n"
                              "surface\n";

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int load_mission(gnc_mission *m)
{
    gnc_error ge;
    if (gnc_mission_parse(MISSION, strlen(MISSION), "window.mission", m, &ge) != 0) {
        fprintf(stderr, "%s\n", ge.msg);
        return 1;
    }
    return 0;
}

/* `mission run`'s loop (app/cmd_mission.c) in the sea world: the state
 * after the step in which the pilot finished, and that step. */
static int headless(const gnc_mission *m, dyn_state *fin, uint64_t *n_done)
{
    dyn_vehicle v;
    dyn_error de;
    size_t len;
    const char *text = dyn_default_vehicle_text(&len);
    ENSURE(dyn_vehicle_parse(text, len, DYN_DEFAULT_VEHICLE_NAME, &v, NULL, &de) == 0);
    wld_world w;
    char msg[512];
    ENSURE(wld_open(&w, "sea", &v, NULL, msg, sizeof msg) == 0);
    memcpy(w.env.current, m->current, sizeof m->current);
    static gnc_pilot p;
    eng_fleet *f = test_mission_fleet(&p, m, &v, &w.env);
    ENSURE(f);
    uint64_t n = 0;
    gnc_event e;
    while (p.phase != GNC_PHASE_DONE && n < 100000) {
        ENSURE(eng_fleet_step(f) == 0);
        n++;
        while (gnc_pilot_next_event(&p, &e))
            ;
    }
    ENSURE(p.phase == GNC_PHASE_DONE && !p.aborted);
    *fin = eng_fleet_states(f)[0];
    *n_done = n;
    eng_fleet_destroy(f);
    wld_close(&w);
    return 0;
}

static ui_app *mission_app(const gnc_mission *m, eng_mode mode, int workers, const char *record,
                           double scale)
{
    ui_def d = test_ui_def("sea", 480, 600);
    d.mode = mode;
    d.workers = workers;
    d.time_scale = scale;
    d.mission = m;
    d.record_path = record;
    d.effects = 0;
    return test_ui_create(&d);
}

/* Draw frames (each takes the newest report) until pred or 60 s. */
#define FRAMES_UNTIL(a, pred)                                      \
    do {                                                           \
        const double t_end_ = wall_s() + 60;                       \
        while (!(pred) && wall_s() < t_end_) {                     \
            ui_pump(a);                                            \
            ui_frame(a);                                           \
            sleep_ms(5);                                           \
        }                                                          \
    } while (0)

static ui_mission_report rep_of(const ui_app *a)
{
    static ui_mission_report r;
    memset(&r, 0, sizeof r);
    ui_mission_get(a, &r);
    return r;
}

static int has_event(const ui_mission_report *r, const char *kind)
{
    for (int i = 0; i < r->recent_count; i++)
        if (strcmp(r->recent[i].kind, kind) == 0)
            return 1;
    return 0;
}

static void press(ui_app *a, int k)
{
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_KEY;
    e.key = k;
    ui_handle_event(a, &e);
}

/* The mission flown in the window in each mode ends in `mission run`'s
 * final state at its step, bit for bit; the tape recorded in the window
 * (serial) replays it, without the mission, to the same state. */
static int test_same_as_headless(void)
{
    static gnc_mission m;
    ENSURE(load_mission(&m) == 0);
    dyn_state ref;
    uint64_t n_ref = 0;
    ENSURE(headless(&m, &ref, &n_ref) == 0);
    const struct {
        eng_mode m;
        int w;
    } modes[] = {{ENG_MODE_SERIAL, 0}, {ENG_MODE_EQUATIONS, 6}, {ENG_MODE_FLEET, 2}};
    char tape[512];
    snprintf(tape, sizeof tape, "%s/window-mission.tape", test_tmp_dir());
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        ui_app *a = mission_app(&m, modes[i].m, modes[i].w, i == 0 ? tape : NULL, 1000);
        ENSURE(a);
        FRAMES_UNTIL(a, rep_of(a).done);
        const ui_mission_report r = rep_of(a);
        ENSURE(r.done);
        ENSURE(eng_fleet_mode(eng_sim_fleet(ui_sim(a))) == modes[i].m);
        if (r.done_step != n_ref || memcmp(&r.done_state, &ref, sizeof ref) != 0) {
            fprintf(stderr, "%s, %d workers: done at step %llu (headless %llu), x %.17g / %.17g\n",
                    eng_mode_name(modes[i].m), modes[i].w, (unsigned long long)r.done_step,
                    (unsigned long long)n_ref, r.done_state.pos[0], ref.pos[0]);
            ui_destroy(a);
            gnc_mission_free(&m);
            return 1;
        }
        ENSURE(has_event(&r, "done"));
        char sum[600];
        bool ab = true;
        ui_mission_summary(a, sum, sizeof sum, &ab);
        ENSURE(!ab && strstr(sum, "completed") != NULL);
        ui_destroy(a);
    }
    /* The tape holds the autopilot's commands at the steps they acted on. */
    dyn_tape t;
    dyn_error de;
    ENSURE(dyn_tape_load(tape, &t, &de) == 0);
    dyn_vehicle v;
    size_t len;
    const char *text = dyn_default_vehicle_text(&len);
    ENSURE(dyn_vehicle_parse(text, len, DYN_DEFAULT_VEHICLE_NAME, &v, NULL, &de) == 0);
    wld_world w;
    char msg[512];
    ENSURE(wld_open(&w, "sea", &v, NULL, msg, sizeof msg) == 0);
    memcpy(w.env.current, m.current, sizeof m.current);
    eng_fleet_def fd = eng_fleet_default_def();
    fd.vehicle = &v;
    fd.count = 1;
    fd.mode = ENG_MODE_SERIAL;
    fd.workers = 0;
    fd.env = w.env;
    eng_fleet *f = eng_fleet_create(&fd, &(eng_error){{0}});
    ENSURE(f);
    eng_fleet_states(f)[0] = t.init;
    eng_fleet_commands(f)[0] = t.init_cmd;
    dyn_tape_player pl;
    dyn_tape_player_init(&pl, &t);
    for (uint64_t n = 0; n < n_ref; n++) {
        dyn_tape_player_advance(&pl, (double)n * 0.01, 0.01, &eng_fleet_commands(f)[0]);
        ENSURE(eng_fleet_step(f) == 0);
    }
    const int same = memcmp(&eng_fleet_states(f)[0], &ref, sizeof ref) == 0;
    if (!same) {
        const double *g = (const double *)&eng_fleet_states(f)[0], *h = (const double *)&ref;
        for (size_t k = 0; k < sizeof ref / sizeof(double); k++)
            if (g[k] != h[k])
                fprintf(stderr, "tape replay: state[%zu] %.17g, headless %.17g\n", k, g[k], h[k]);
    }
    eng_fleet_destroy(f);
    wld_close(&w);
    dyn_tape_free(&t);
    gnc_mission_free(&m);
    ENSURE(same);
    return 0;
}


/* C takes over (the autopilot leaves the commands to the keys), A hands
 * back (it flies on to the end); both are events; the panel says so. */
static int test_take_over_hand_back(void)
{
    static gnc_mission m;
    ENSURE(load_mission(&m) == 0);
    ui_app *a = mission_app(&m, ENG_MODE_SERIAL, 0, NULL, 4);
    ENSURE(a);
    int rect[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_MISSION, rect)); /* shown by default */
    /* In the smallest window the layout serves, the default panels and
     * the Mission panel do not overlap. */
    ui_event rs;
    memset(&rs, 0, sizeof rs);
    rs.kind = UI_EV_RESIZE;
    rs.x = 1024;
    rs.y = 600;
    ui_handle_event(a, &rs);
    const ui_panel_id shown[] = {UI_PANEL_MASTER, UI_PANEL_CONTROLS, UI_PANEL_PERFORMANCE,
                                 UI_PANEL_FRAMES, UI_PANEL_MISSION};
    for (int i = 0; i < 5; i++)
        for (int j = i + 1; j < 5; j++) {
            int r1[4], r2[4];
            ENSURE(ui_panel_rect(a, shown[i], r1) && ui_panel_rect(a, shown[j], r2));
            ENSURE(r1[0] + r1[2] <= r2[0] || r2[0] + r2[2] <= r1[0] || r1[1] + r1[3] <= r2[1] ||
                   r2[1] + r2[3] <= r1[1]);
            ENSURE(r1[0] >= 0 && r1[0] + r1[2] <= 1024 && r1[1] + r1[3] <= 600);
        }
    FRAMES_UNTIL(a, rep_of(a).step > 300);
    /* The autopilot flies: the keys are refused. */
    const unsigned long sent = ui_commands_sent(a);
    press(a, UI_KEY_LEFT);
    ENSURE(ui_commands_sent(a) == sent);
    ENSURE(strstr(ui_status(a), "C takes over") != NULL);
    char text[4096];
    ui_mission_panel_text(a, text, sizeof text);
    ENSURE(strstr(text, "Mission\twindow test\n") != NULL);
    ENSURE(strstr(text, "Phase\trunning\n") != NULL);
    ENSURE(strstr(text, "Leg\tline 7: goto 30 0 (1/3)") != NULL);
    ENSURE(strstr(text, "Cross-track\t") != NULL && strstr(text, "To go\t") != NULL);
    ENSURE(strstr(text, "Navigator\tdead reckoning N ") != NULL);
    ENSURE(strstr(text, "leg_begun L7") != NULL);
    /* Take over. */
    press(a, 'c');
    FRAMES_UNTIL(a, rep_of(a).pilot.manual);
    ui_mission_report r = rep_of(a);
    ENSURE(r.pilot.manual && has_event(&r, "take_over"));
    const double before = ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER];
    press(a, UI_KEY_LEFT); /* 2 deg more rudder than the autopilot had */
    press(a, UI_KEY_LEFT);
    ENSURE(ui_commands_sent(a) == sent + 3);
    /* The frame drawn may be older than the keys: wait for them. */
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] != before);
    const double rud = ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER];
    ENSURE(rud != before);
    const uint64_t s0 = rep_of(a).step;
    FRAMES_UNTIL(a, rep_of(a).step > s0 + 250); /* many autopilot periods */
    if (ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] != rud) {
        const ui_mission_report rr = rep_of(a);
        fprintf(stderr, "rudder %.17g then %.17g (step %llu -> %llu), manual %d, phase %d\n", rud,
                ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER], (unsigned long long)s0,
                (unsigned long long)rr.step, rr.pilot.manual, (int)rr.pilot.phase);
        return 1;
    }
    ui_mission_panel_text(a, text, sizeof text);
    ENSURE(strstr(text, "Phase\tmanual") != NULL);
    /* Hand back: the autopilot has the commands again, on the leg the
     * mission had reached. Guidance runs on while the pilot flies, so a leg
     * may end by hand: how much mission time that is depends on the frames
     * (time_scale 4 under load), so the leg is compared with the one the
     * hand_back event names and the one just before it, never a fixed one. */
    const ui_mission_report rb = rep_of(a);
    press(a, 'a');
    FRAMES_UNTIL(a, !rep_of(a).pilot.manual);
    r = rep_of(a);
    ENSURE(!r.pilot.manual && has_event(&r, "hand_back"));
    const gnc_event *hb = NULL;
    for (int i = 0; i < r.recent_count; i++)
        if (strcmp(r.recent[i].kind, "hand_back") == 0)
            hb = &r.recent[i];
    ENSURE(hb != NULL);
    if (r.pilot.phase != GNC_PHASE_RUNNING || r.pilot.step < rb.pilot.step ||
        r.pilot.step < 0 || hb->leg != m.steps[r.pilot.step].line ||
        !strstr(hb->detail, "on the current leg")) {
        fprintf(stderr, "hand back: phase %d step %d (before %d, line %d), event line %d: %s\n",
                (int)r.pilot.phase, r.pilot.step, rb.pilot.step,
                r.pilot.step >= 0 ? m.steps[r.pilot.step].line : 0, hb->leg, hb->detail);
        return 1;
    }
    const uint64_t s1 = r.step;
    FRAMES_UNTIL(a, rep_of(a).step > s1 + 50);
    ENSURE(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] != rud);
    press(a, UI_KEY_LEFT); /* refused again */
    ENSURE(ui_commands_sent(a) == sent + 4);
    ui_destroy(a);
    gnc_mission_free(&m);
    return 0;
}

/* The recorder's "Record to" path: click the row, erase, type, Return. */
static int type_path(ui_app *a, const char *path)
{
    press(a, UI_KEY_F1 + 4); /* F5: the recorder */
    int row = ui_row_find(a, UI_PANEL_RECORDER, "recfile"), rc[4];
    ENSURE(row >= 0 && ui_row_rect(a, UI_PANEL_RECORDER, row, rc));
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_MOUSE_DOWN;
    e.button = 1;
    e.x = rc[0] + rc[2] / 2;
    e.y = rc[1] + rc[3] / 2;
    ui_handle_event(a, &e);
    e.kind = UI_EV_MOUSE_UP;
    ui_handle_event(a, &e);
    for (int i = 0; i < 600; i++)
        press(a, UI_KEY_BACKSPACE);
    for (size_t i = 0; i < strlen(path); i += 20) {
        memset(&e, 0, sizeof e);
        e.kind = UI_EV_TEXT;
        snprintf(e.text, sizeof e.text, "%.20s", path + i);
        ui_handle_event(a, &e);
    }
    press(a, UI_KEY_RETURN);
    return 0;
}

/* Record and Stop restart the window's sim from the state drawn: the
 * mission goes on from there (its time, its leg, its events), the tape
 * starts there, and the run still ends as the mission does. */
static int test_record_mid_mission(void)
{
    static gnc_mission m;
    ENSURE(load_mission(&m) == 0);
    ui_app *a = mission_app(&m, ENG_MODE_EQUATIONS, 2, NULL, 8);
    ENSURE(a);
    FRAMES_UNTIL(a, rep_of(a).pilot.step == 0 && rep_of(a).step > 200);
    ui_mission_report r0 = rep_of(a);
    ENSURE(r0.pilot.step == 0);
    char tape[512];
    snprintf(tape, sizeof tape, "%s/mid-mission.tape", test_tmp_dir());
    ENSURE(type_path(a, tape) == 0);
    press(a, 'r');
    ENSURE(ui_recording(a) != NULL);
    ui_mission_report r1 = rep_of(a); /* the new sim's start: the state drawn */
    ENSURE(r1.step == r0.step && r1.base == r0.step && r1.pilot.step == r0.pilot.step);
    ENSURE(r1.events_total == r0.events_total);
    FRAMES_UNTIL(a, rep_of(a).step > r0.step + 300);
    r1 = rep_of(a);
    ENSURE(r1.base == r0.step && r1.pilot.updates > r0.pilot.updates);
    ENSURE(!has_event(&r1, "take_over"));
    press(a, 'x'); /* stop recording: restarts again, the mission flies on */
    ENSURE(ui_recording(a) == NULL);
    for (int i = 0; i < 3; i++)
        press(a, ']'); /* x64 to the end */
    FRAMES_UNTIL(a, rep_of(a).done);
    const ui_mission_report r2 = rep_of(a);
    ENSURE(r2.done && !r2.pilot.aborted && r2.base > r0.step);
    /* One leg_begun per leg, none repeated by the restarts. */
    int legs = 0;
    for (int i = 0; i < r2.recent_count; i++)
        legs += strcmp(r2.recent[i].kind, "leg_begun") == 0;
    ENSURE(r2.events_total == 7 && legs == 3);
    ui_destroy(a);
    FILE *f = fopen(tape, "r");
    ENSURE(f);
    fclose(f);
    gnc_mission_free(&m);
    return 0;
}

/* Issue 12 in the window: a mission with noisy sensors, the DVL filter, a
 * sonar, an altimeter that fails at 2 s and a compass that drifts from
 * 1 s. */
static const char SENSED[] = "# auvsim mission 1\n"
                             "name sensed\n"
                             "start x=0 y=0 z=10 psi=0 u=1.5\n"
                             "sensors noisy\n"
                             "navigation dvl\n"
                             "sonar beams=9 rows=1 width=40 height=10 range=60 rate=2\n"
                             "fault kind=altimeter_dropout at=2\n"
                             "fault kind=compass_drift at=1 rate=0.5\n"
                             "goto x=300 y=0 z=10\n";

static int value_of(const char *text, const char *key, char *out, size_t size)
{
    char k[80];
    snprintf(k, sizeof k, "%s\t", key);
    for (const char *l = text; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        if (strncmp(l, k, strlen(k)) == 0) {
            const char *v = l + strlen(k), *e = strchr(v, '\n');
            snprintf(out, size, "%.*s", (int)(e ? e - v : (long)strlen(v)), v);
            return 1;
        }
    fprintf(stderr, "no row %s in:\n%s", key, text);
    return 0;
}

/* The Sensors panel shows the report's measurements, the faults and the
 * lock states; every row of it and the Mission panel's numeric rows fit
 * the panels' widths (the renderer's font measures them); the Nav error
 * row states the 95 % ellipse of the filter's covariance. */
static int test_sensors_panel(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(SENSED, strlen(SENSED), "sensed.mission", &m, &ge) == 0);
    ui_app *a = mission_app(&m, ENG_MODE_SERIAL, 0, NULL, 4);
    ENSURE(a);
    char text[4096], v[400], want[400];
    ui_sensors_panel_text(a, text, sizeof text);
    ENSURE(value_of(text, "Models", v, sizeof v) && strncmp(v, "noisy (seeded)", 14) == 0);
    FRAMES_UNTIL(a, rep_of(a).step > 400);
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_KEY;
    e.key = ' '; /* pause: the report stands still while it is read */
    ui_handle_event(a, &e);
    const uint64_t paused_at = rep_of(a).step;
    FRAMES_UNTIL(a, ui_snapshot(a)->paused);
    for (int i = 0; i < 3; i++)
        ui_frame(a);
    const ui_mission_report r = rep_of(a);
    ENSURE(r.step >= paused_at && r.step > 400);
    const gnc_meas *me = &r.pilot.meas;
    ui_sensors_panel_text(a, text, sizeof text);
    /* The depth gauge: metres and feet, about the true depth. */
    snprintf(want, sizeof want, "%.2f m (%.1f ft)", me->depth, me->depth / 0.3048);
    ENSURE(value_of(text, "Depth", v, sizeof v) && strcmp(v, want) == 0);
    ENSURE(fabs(me->depth - ui_snapshot(a)->state.pos[2]) < 0.5);
    /* The altimeter failed at 2 s: said so. */
    ENSURE(value_of(text, "Altitude", v, sizeof v) && strcmp(v, "DROPPED (fault): no altitude") == 0);
    ENSURE(r.pilot.fx.sensor.dropout == GNC_DROP_ALTIMETER);
    /* The compass drifts at 0.5 deg/s from 1 s. */
    ENSURE(value_of(text, "Heading", v, sizeof v));
    snprintf(want, sizeof want, "%.1f deg, FAULT drift %+.1f deg", ui_heading_deg(me->psi),
             r.pilot.fx.sensor.heading_bias / DYN_DEG);
    ENSURE(strcmp(v, want) == 0 && r.pilot.fx.sensor.heading_bias > 1.0 * DYN_DEG);
    char r0[32], r1[32], r2[32];
    snprintf(want, sizeof want, "%s %s %s deg/s", ui_signed_deg(me->nu[3], 2, r0, sizeof r0),
             ui_signed_deg(me->nu[4], 2, r1, sizeof r1), ui_signed_deg(me->nu[5], 2, r2, sizeof r2));
    ENSURE(value_of(text, "Rates p q r", v, sizeof v) && strcmp(v, want) == 0);
    /* The DVL: its lock as the measurement has it, the velocity it gives. */
    ENSURE(value_of(text, "DVL lock", v, sizeof v));
    ENSURE(me->dvl_bottom ? strncmp(v, "bottom (", 8) == 0
                          : strncmp(v, "water (", 7) == 0 || strncmp(v, "none: ", 6) == 0);
    const double *dv = me->dvl_bottom ? me->dvl_ground : me->dvl_water;
    snprintf(want, sizeof want, "%.2f kn, u v w %+.2f %+.2f %+.2f",
             hypot(dv[0], dv[1]) * 3600 / 1852, dv[0], dv[1], dv[2]);
    ENSURE(value_of(text, me->dvl_bottom ? "DVL ground" : "DVL water", v, sizeof v) &&
           strcmp(v, want) == 0);
    ENSURE(fabs(dv[0] - ui_snapshot(a)->state.nu[0]) < 0.2); /* about the speed flown */
    /* Submerged: no GPS; the sonar scans. */
    snprintf(want, sizeof want, "no fix (submerged, %.1f m)", me->depth);
    ENSURE(value_of(text, "GPS", v, sizeof v) && strcmp(v, want) == 0);
    ENSURE(value_of(text, "Sonar", v, sizeof v) && strstr(v, ", 9 beams") != NULL);
    ENSURE(r.pilot.fx.sonar.scans > 0);
    ENSURE(value_of(text, "Dropped", v, sizeof v) && strncmp(v, "dvl ", 4) == 0);
    ENSURE(r.pilot.phase == GNC_PHASE_RUNNING);
    /* Everything fits the panel's width. */
    char cut[400];
    if (ui_panel_cut_rows(a, UI_PANEL_SENSORS, cut, sizeof cut) != 0) {
        fprintf(stderr, "Sensors rows cut: %s\n%s", cut, text);
        return 1;
    }
    ui_mission_panel_text(a, text, sizeof text);
    ENSURE(ui_panel_cut_rows(a, UI_PANEL_MISSION, cut, sizeof cut) >= 0);
    const char *numeric[] = {"Phase", "Heading", "Depth", "Speed", "Cross-track", "To go",
                             "Navigator", "Nav error"};
    for (size_t i = 0; i < sizeof numeric / sizeof numeric[0]; i++) {
        char k[40];
        snprintf(k, sizeof k, ",%s,", numeric[i]);
        char list[420];
        snprintf(list, sizeof list, ",%s,", cut);
        if (strstr(list, k)) {
            fprintf(stderr, "Mission row %s cut (cut: %s)\n", numeric[i], cut);
            return 1;
        }
    }
    /* The Nav error row: the 95 % ellipse of the filter's P. */
    double maj, mnr, ang;
    const gnc_nav *n = &r.pilot.nav;
    ENSURE(n->mode == GNC_NAV_DVL);
    ENSURE(ui_nav_ellipse(n->P[0][0], n->P[0][1], n->P[1][1], UI_NAV_CONFIDENCE, &maj, &mnr, &ang));
    ENSURE(maj > 0 && maj >= mnr);
    snprintf(want, sizeof want, "95%% %.1f x %.1f m", maj, mnr);
    ENSURE(value_of(text, "Nav error", v, sizeof v) && strstr(v, want) != NULL);
    ENSURE(value_of(text, "Navigator", v, sizeof v) && strncmp(v, "dvl N ", 6) == 0);
    /* No particle filter: no cloud. */
    ENSURE(r.particle_count == 0 && r.particle_total == 0);
    ui_destroy(a);
    gnc_mission_free(&m);
    return 0;
}

/* The window's mission heads north: its heading reference reads 0.0 (not
 * 360.0); the heading and rudder rules every panel uses. */
static int test_heading_zero(void)
{
    ENSURE(ui_heading_deg(0) == 0);
    char b[64];
    snprintf(b, sizeof b, "%.1f", ui_heading_deg(2 * DYN_PI - 1e-5));
    ENSURE(strcmp(b, "0.0") == 0);
    snprintf(b, sizeof b, "%.1f", ui_heading_deg(-1e-12));
    ENSURE(strcmp(b, "0.0") == 0);
    snprintf(b, sizeof b, "%.1f", ui_heading_deg(-10 * DYN_DEG));
    ENSURE(strcmp(b, "350.0") == 0);
    snprintf(b, sizeof b, "%.1f", ui_heading_deg(4 * DYN_PI + 90 * DYN_DEG));
    ENSURE(strcmp(b, "90.0") == 0);
    ui_rudder_text(0.04 * DYN_DEG, b, sizeof b);
    ENSURE(strcmp(b, "0.0 deg") == 0);
    ui_rudder_text(-0.04 * DYN_DEG, b, sizeof b);
    ENSURE(strcmp(b, "0.0 deg") == 0);
    ui_rudder_text(-0.0, b, sizeof b);
    ENSURE(strcmp(b, "0.0 deg") == 0);
    ui_rudder_text(3 * DYN_DEG, b, sizeof b);
    ENSURE(strcmp(b, "3.0 deg port") == 0);
    ui_rudder_text(-1.5 * DYN_DEG, b, sizeof b);
    ENSURE(strcmp(b, "1.5 deg stbd") == 0);
    static gnc_mission m;
    ENSURE(load_mission(&m) == 0);
    ui_app *a = mission_app(&m, ENG_MODE_SERIAL, 0, NULL, 1);
    ENSURE(a);
    FRAMES_UNTIL(a, rep_of(a).step > 30);
    const ui_mission_report r = rep_of(a);
    char text[4096], v[400];
    ui_mission_panel_text(a, text, sizeof text);
    ENSURE(value_of(text, "Heading", v, sizeof v));
    if (fabs(remainder(r.pilot.ref.psi, 2 * DYN_PI)) < 0.04 * DYN_DEG &&
        strncmp(v, "ref 0.0 deg, now ", 17) != 0) {
        fprintf(stderr, "heading row '%s' (ref %.17g rad)\n", v, r.pilot.ref.psi);
        return 1;
    }
    ENSURE(strncmp(v, "ref 0.0 deg", 11) == 0); /* the first leg runs due north */
    ui_destroy(a);
    gnc_mission_free(&m);
    return 0;
}

/* The uncertainty ellipse is P's eigen-decomposition, at the 95 % radius
 * of a 2-D Gaussian. */
static int test_nav_ellipse(void)
{
    const double k = sqrt(-2 * log(0.05)); /* 2.4477 */
    ENSURE(fabs(1 - exp(-k * k / 2) - 0.95) < 1e-12);
    const double cases[][3] = {{4, 1.5, 1}, {1, -0.7, 3}, {2, 0, 2}, {9, 0, 1}, {1, 0, 9},
                               {1e-6, 2e-7, 5e-6}, {2.5e5, -1.2e5, 1e5}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const double xx = cases[i][0], xy = cases[i][1], yy = cases[i][2];
        double maj, mnr, ang;
        ENSURE(ui_nav_ellipse(xx, xy, yy, 0.95, &maj, &mnr, &ang));
        ENSURE(maj >= mnr && mnr >= 0 && ang >= -DYN_PI / 2 - 1e-12 && ang <= DYN_PI / 2 + 1e-12);
        /* (cos, sin) of the angle is the eigenvector of the larger
         * eigenvalue (maj / k)^2, its normal that of (mnr / k)^2. */
        const double l1 = (maj / k) * (maj / k), l2 = (mnr / k) * (mnr / k);
        const double c = cos(ang), s = sin(ang), sc = xx + yy;
        ENSURE(fabs(xx * c + xy * s - l1 * c) <= 1e-9 * sc);
        ENSURE(fabs(xy * c + yy * s - l1 * s) <= 1e-9 * sc);
        ENSURE(fabs(-xx * s + xy * c + l2 * s) <= 1e-9 * sc);
        ENSURE(fabs(-xy * s + yy * c - l2 * c) <= 1e-9 * sc);
        /* Trace and determinant kept. */
        ENSURE(fabs(l1 + l2 - sc) <= 1e-9 * sc);
        ENSURE(fabs(l1 * l2 - (xx * yy - xy * xy)) <= 1e-9 * sc * sc);
    }
    double maj, mnr, ang;
    ENSURE(ui_nav_ellipse(9, 0, 1, 0.95, &maj, &mnr, &ang) && ang == 0 && fabs(maj - 3 * k) < 1e-12);
    ENSURE(ui_nav_ellipse(1, 0, 9, 0.95, &maj, &mnr, &ang) && fabs(ang - DYN_PI / 2) < 1e-12);
    /* Not covariances: refused, never drawn. */
    ENSURE(!ui_nav_ellipse(-1, 0, 1, 0.95, &maj, &mnr, &ang));
    ENSURE(!ui_nav_ellipse(1, 2, 1, 0.95, &maj, &mnr, &ang));
    ENSURE(!ui_nav_ellipse(NAN, 0, 1, 0.95, &maj, &mnr, &ang));
    ENSURE(!ui_nav_ellipse(1, 0, INFINITY, 0.95, &maj, &mnr, &ang));
    ENSURE(!ui_nav_ellipse(1, 0, 1, 1.0, &maj, &mnr, &ang));
    return 0;
}

/* A TAN mission: the particles reach the window (every one of them, as
 * offsets from their mean), their spread the size of the filter's P. */
static const char TAN[] = "# auvsim mission 1\n"
                          "name tan window\n"
                          "start x=1800 y=2400 z=40 psi=45 u=1.5\n"
                          "sensors noisy\n"
                          "navigation tan particles=150 interval=1\n"
                          "goto x=2100 y=2700 altitude=30\n";

static int test_tan_cloud(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(TAN, strlen(TAN), "tan.mission", &m, &ge) == 0);
    /* a chart to match the ranges against: the full bay (a coarser one has
     * other depths at the canyon head) */
    ui_def d = test_ui_def("bay", 480, 600);
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 4;
    d.mission = &m;
    d.effects = 0;
    ui_app *a = test_ui_create(&d);
    ENSURE(a);
    FRAMES_UNTIL(a, rep_of(a).pilot.nav.tan_fixes > 2 || ui_snapshot(a)->t > 30);
    const ui_mission_report r = rep_of(a);
    if (r.pilot.nav.tan_fixes <= 2)
        fprintf(stderr, "tan: %ld fixes by step %llu, alt range %g, beams %g %g, depth %g, t %g\n",
                r.pilot.nav.tan_fixes, (unsigned long long)r.step, r.pilot.meas.alt_range,
                r.pilot.meas.dvl_beam[0], r.pilot.meas.dvl_beam[1], r.pilot.meas.depth,
                r.pilot.meas.t);
    if (!(r.particle_total == 150 && r.particle_count == 150 && r.pilot.nav.tan_fixes > 2)) {
        fprintf(stderr, "particles %d of %d, %ld fixes, step %llu, status %s\n", r.particle_count,
                r.particle_total, r.pilot.nav.tan_fixes, (unsigned long long)r.step, ui_status(a));
        return 1;
    }
    double mx = 0, my = 0;
    for (int i = 0; i < r.particle_count; i++) {
        ENSURE(isfinite(r.particle_dxy[i][0]) && isfinite(r.particle_dxy[i][1]));
        mx += r.particle_dxy[i][0] / r.particle_count;
        my += r.particle_dxy[i][1] / r.particle_count;
    }
    double sxx = 0, syy = 0;
    for (int i = 0; i < r.particle_count; i++) {
        sxx += (r.particle_dxy[i][0] - mx) * (r.particle_dxy[i][0] - mx) / r.particle_count;
        syy += (r.particle_dxy[i][1] - my) * (r.particle_dxy[i][1] - my) / r.particle_count;
    }
    const double pxx = r.pilot.nav.P[0][0], pyy = r.pilot.nav.P[1][1];
    ENSURE(pxx > 0 && sxx > 0 && pyy > 0 && syy > 0);
    /* The cloud and P agree in size on both axes (P is the cloud's at each
     * terrain update, then grows by the process noise until the next). */
    ENSURE(sxx < 10 * pxx && sxx > pxx / 10);
    ENSURE(syy < 10 * pyy && syy > pyy / 10);
    char text[4096], v[400];
    ui_mission_panel_text(a, text, sizeof text);
    ENSURE(value_of(text, "Navigator", v, sizeof v) && strncmp(v, "tan N ", 6) == 0);
    ui_destroy(a);
    gnc_mission_free(&m);
    return 0;
}

const test_case test_ui_mission_cases[] = {
    {"same_as_headless", test_same_as_headless},
    {"take_over_hand_back", test_take_over_hand_back},
    {"record_mid_mission", test_record_mid_mission},
    {"sensors_panel", test_sensors_panel},
    {"heading_zero", test_heading_zero},
    {"nav_ellipse", test_nav_ellipse},
    {"tan_cloud", test_tan_cloud},
    {NULL, NULL},
};
