/* SPDX-License-Identifier: MIT
 * Issue 12's faults from a tape line and from a key in the window, and the
 * window's obstacle contacts as `collision` events: the tape's fault lines
 * (parse, errors, the mission's names), a fault struck by a key recorded
 * on the tape and replayed bit for bit in every mode, a contact in the
 * window the same event as `mission run`'s. Headless (EGL), with the
 * sim's threads: labelled threads too. */
#include "harness.h"
#include "harness_sim.h"
#include "ui.h"
#include "wld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

#define FRAMES_UNTIL(a, pred)                                      \
    do {                                                           \
        const double t_end_ = wall_s() + 60;                       \
        while (!(pred) && wall_s() < t_end_) {                     \
            ui_pump(a);                                            \
            ui_frame(a);                                           \
            sleep_ms(5);                                           \
        }                                                          \
    } while (0)

static void press(ui_app *a, int k)
{
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_KEY;
    e.key = k;
    ui_handle_event(a, &e);
}

static int default_vehicle(dyn_vehicle *v)
{
    dyn_error de;
    size_t len;
    const char *text = dyn_default_vehicle_text(&len);
    ENSURE(dyn_vehicle_parse(text, len, DYN_DEFAULT_VEHICLE_NAME, v, NULL, &de) == 0);
    return 0;
}

/* The fault lines: the mission's names and values, their times, and every
 * mistake a file:line error. */
static int test_tape_fault_lines(void)
{
    for (int k = 0; k < DYN_FAULT_KIND_COUNT; k++) /* the mission's vocabulary */
        ENSURE(strcmp(dyn_fault_kind_name(k), gnc_fault_kind_name((gnc_fault_kind)k)) == 0);
    static const char ok[] = "# auvsim tape 1\ninit u=1\n2 stern=3\n2.5 fault kind=stern_jam "
                             "angle=-7.5\n3 fault kind=prop_limit fraction=0.25\n4 fault "
                             "kind=bow_lost\n";
    dyn_tape t;
    dyn_error de;
    ENSURE(dyn_tape_parse(ok, strlen(ok), "f.tape", &t, &de) == 0);
    ENSURE(t.event_count == 1 && t.fault_count == 3);
    ENSURE(t.faults[0].kind == DYN_FAULT_STERN_JAM && t.faults[0].line == 4);
    ENSURE(t.faults[0].value == -7.5 * DYN_DEG && t.faults[0].t == 2.5);
    ENSURE(t.faults[1].kind == DYN_FAULT_PROP_LIMIT && t.faults[1].value == 0.25);
    ENSURE(dyn_tape_duration(&t) == 14); /* the last line + 10 s: a fault line counts */
    /* Played: struck at their steps, holding whatever is commanded. */
    dyn_vehicle v;
    ENSURE(default_vehicle(&v) == 0);
    dyn_tape_player p;
    dyn_tape_player_init(&p, &t);
    dyn_faults f;
    dyn_faults_init(&f);
    ENSURE(dyn_tape_player_faults(&p, 2.49, 0.01, &f) == 0);
    ENSURE(dyn_tape_player_faults(&p, 2.5, 0.01, &f) == 1);
    ENSURE(dyn_tape_player_faults(&p, 4.0, 0.01, &f) == 2);
    dyn_command c;
    memset(&c, 0, sizeof c);
    c.act[DYN_ACT_STERN] = 10 * DYN_DEG;
    c.act[DYN_ACT_BOW_PORT] = c.act[DYN_ACT_BOW_STBD] = 5 * DYN_DEG;
    c.act[DYN_ACT_RUDDER] = 4 * DYN_DEG;
    c.act[DYN_ACT_RPM] = v.act_max[DYN_ACT_RPM];
    dyn_faults_apply(&f, &v, &c);
    ENSURE(c.act[DYN_ACT_STERN] == -7.5 * DYN_DEG);
    ENSURE(c.act[DYN_ACT_BOW_PORT] == 0 && c.act[DYN_ACT_BOW_STBD] == 0);
    ENSURE(c.act[DYN_ACT_RUDDER] == 4 * DYN_DEG);
    ENSURE(c.act[DYN_ACT_RPM] == 0.25 * v.act_max[DYN_ACT_RPM]);
    char buf[200];
    dyn_faults_describe(&f, buf, sizeof buf);
    ENSURE(strcmp(buf, "stern_jam -8 deg, bow_lost, prop_limit 25%") == 0 ||
           strcmp(buf, "stern_jam -7 deg, bow_lost, prop_limit 25%") == 0);
    dyn_tape_free(&t);
    static const struct {
        const char *line, *msg;
    } bad[] = {
        {"5 fault", "f.tape:3: fault: kind= is required"},
        {"5 fault kind=stern_jm angle=2", "f.tape:3: fault: kind='stern_jm': unknown"},
        {"5 fault kind=depth_dropout", "f.tape:3: fault: kind='depth_dropout' is a sensor fault"},
        {"5 fault kind=stern_jam", "f.tape:3: fault: stern_jam needs angle= (degrees)"},
        {"5 fault kind=prop_lost angle=3", "f.tape:3: fault: prop_lost takes no angle="},
        {"5 fault kind=prop_limit", "f.tape:3: fault: prop_limit needs fraction="},
        {"5 fault kind=prop_limit fraction=1", "f.tape:3: fault: fraction=1: 0 to below 1"},
        {"5 fault kind=rudder_jam angle=91", "f.tape:3: fault: angle=91: -90 to 90 degrees"},
        {"5 fault kind=rudder_jam angle=inf", "f.tape:3: fault: angle: 'inf' is not a finite"},
        {"5 fault kind=prop_lost at=5", "f.tape:3: fault: at= is a mission's"},
        {"5 fault kind=prop_lost when=depth>3", "f.tape:3: fault: when= is a mission's"},
        {"5 fault kind=prop_lost kind=prop_lost", "f.tape:3: fault: kind given twice"},
        {"5 fault kind=prop_lost rpm=3", "f.tape:3: fault: unknown key 'rpm'"},
        {"1 fault kind=prop_lost", "f.tape:3: time 1 is before 2 on line 2"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[200];
        snprintf(text, sizeof text, "init u=1\n2 rudder=1\n%s\n", bad[i].line);
        if (dyn_tape_parse(text, strlen(text), "f.tape", &t, &de) == 0 ||
            strncmp(de.msg, bad[i].msg, strlen(bad[i].msg)) != 0) {
            fprintf(stderr, "'%s': got '%s', want '%s...'\n", bad[i].line, de.msg, bad[i].msg);
            return 1;
        }
    }
    /* A fault line followed by a change at an earlier time is refused too. */
    static const char order[] = "init u=1\n5 fault kind=prop_lost\n4 rudder=1\n";
    ENSURE(dyn_tape_parse(order, strlen(order), "f.tape", &t, &de) != 0);
    ENSURE(strncmp(de.msg, "f.tape:3: time 4 is before 5 on line 2", 38) == 0);
    return 0;
}

/* The tape at path replayed by the engine (as `auvsim run` plays it) in
 * `world`: the state at its end and the faults in force there. */
static int replay_in(const char *path, const char *world, eng_mode mode, int workers,
                     dyn_state *out, dyn_faults *faults, dyn_sensor_faults *sensor)
{
    dyn_vehicle v;
    ENSURE(default_vehicle(&v) == 0);
    wld_world w;
    char msg[512];
    ENSURE(wld_open(&w, world, &v, NULL, msg, sizeof msg) == 0);
    dyn_tape t;
    dyn_error de;
    if (dyn_tape_load(path, &t, &de) != 0) {
        fprintf(stderr, "%s\n", de.msg);
        return 1;
    }
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = &v;
    d.fleet.count = 1;
    d.fleet.mode = mode;
    d.fleet.workers = workers;
    d.fleet.env = w.env;
    d.init = t.init;
    d.init_cmd = t.init_cmd;
    d.tape = &t;
    d.time_scale = 0;
    d.stop_at = dyn_tape_duration(&t);
    eng_error ee;
    eng_sim *s = eng_sim_create(&d, &ee);
    ENSURE(s);
    eng_sim_wait(s);
    bool fresh;
    const eng_snapshot *snap = eng_sim_snapshot(s, &fresh);
    ENSURE(snap && !eng_sim_failure(s)[0]);
    *out = snap->state;
    *faults = snap->faults;
    if (sensor)
        *sensor = snap->sensor_faults;
    eng_sim_destroy(s);
    dyn_tape_free(&t);
    wld_close(&w);
    return 0;
}

/* The tape replayed in the pool: the state at its end, with the stern
 * planes' jam in force there. */
static int replay(const char *path, eng_mode mode, int workers, dyn_state *out)
{
    dyn_faults f;
    ENSURE(replay_in(path, "pool", mode, workers, out, &f, NULL) == 0);
    ENSURE(f.struck == 1u << DYN_FAULT_STERN_JAM);
    return 0;
}

static int contains(const char *path, const char *what)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    static char buf[1 << 16];
    const size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, what) != NULL;
}

/* F then 2 in the window jams the stern planes where they are: the hold
 * is in force (and shown), it is on the tape the recorder writes as the
 * tape's fault line, and that tape replays the flight bit for bit in
 * every mode. */
static int test_fault_key_recorded(void)
{
    char tape[512];
    snprintf(tape, sizeof tape, "%s/fault-key.tape", test_tmp_dir());
    ui_def d = ui_default_def();
    d.world = "pool";
    d.window = false;
    d.threaded = false;
    d.width = 800;
    d.height = 480;
    d.record_path = tape;
    d.time_scale = 4;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    ui_pump(a);
    for (int i = 0; i < 3; i++)
        press(a, '='); /* some way on */
    for (int i = 0; i < 4; i++)
        press(a, UI_KEY_UP); /* stern planes up 8 deg */
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 1.0);
    press(a, 'f');
    ENSURE(strstr(ui_status(a), "fault keys") != NULL);
    press(a, '2');
    ENSURE(strstr(ui_status(a), "fault stern_jam at ") != NULL);
    FRAMES_UNTIL(a, ui_snapshot(a)->faults.struck != 0);
    const eng_snapshot *s = ui_snapshot(a);
    ENSURE(s->faults.struck == 1u << DYN_FAULT_STERN_JAM);
    const double held = s->faults.hold[DYN_ACT_STERN];
    ENSURE(held > 0 && held <= 8 * DYN_DEG);
    ENSURE(s->cmd.act[DYN_ACT_STERN] == held);
    for (int i = 0; i < 8; i++)
        press(a, UI_KEY_DOWN); /* the planes do not answer */
    press(a, UI_KEY_LEFT);     /* the rudder does */
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] > 0);
    s = ui_snapshot(a);
    ENSURE(s->cmd.act[DYN_ACT_STERN] == held && s->cmd.act[DYN_ACT_RUDDER] > 0);
    /* Any other key after F cancels and does its own work. */
    press(a, 'f');
    /* AUVSIM_FAULTS_PNG=F.png: the window now (the fault keys over the
     * faults in force), to look at. */
    const char *png = getenv("AUVSIM_FAULTS_PNG");
    if (png) {
        ENSURE(ui_frame(a) == 0);
        ENSURE(ui_screenshot(a, png, err, sizeof err) == 0);
    }
    press(a, 'g');
    ENSURE(strstr(ui_status(a), "no fault struck") != NULL);
    press(a, ' ');
    FRAMES_UNTIL(a, ui_snapshot(a)->paused);
    ENSURE(ui_snapshot(a)->paused);
    const dyn_state flown = ui_snapshot(a)->state;
    ui_destroy(a); /* closes the tape at the paused step */
    ENSURE(contains(tape, " fault kind=stern_jam angle="));
    const struct {
        eng_mode m;
        int w;
    } modes[] = {{ENG_MODE_SERIAL, 0}, {ENG_MODE_EQUATIONS, 6}, {ENG_MODE_FLEET, 2}};
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        dyn_state got;
        ENSURE(replay(tape, modes[i].m, modes[i].w, &got) == 0);
        if (memcmp(&got, &flown, sizeof got) != 0) {
            fprintf(stderr, "%s, %d workers: replay at x %.17g z %.17g, flown %.17g %.17g\n",
                    eng_mode_name(modes[i].m), modes[i].w, got.pos[0], got.pos[2], flown.pos[0],
                    flown.pos[2]);
            return 1;
        }
    }
    return 0;
}

/* An obstacle in the way with the sonar and the replanner off: the
 * window's contact is a `collision` event, the one `mission run` logs
 * (its loop: the check after every step). */
static const char COLLIDE[] = "# auvsim mission 1\n"
                              "start x=0 y=0 z=10 psi=0 u=1.5\n"
                              "sonar off\n"
                              "avoid off\n"
                              "obstacle shape=sphere x=14 y=0 z=10 radius=2 name=mine\n"
                              "speed 1.5\n"
                              "goto x=40 y=0 z=10\n";

static int headless_collision(const gnc_mission *m, gnc_event *out)
{
    dyn_vehicle v;
    ENSURE(default_vehicle(&v) == 0);
    wld_world w;
    char msg[512];
    ENSURE(wld_open(&w, "sea", &v, NULL, msg, sizeof msg) == 0);
    w.env.obstacles = m->fx.obstacles;
    w.env.obstacle_count = m->fx.obstacle_count;
    static gnc_pilot p;
    eng_fleet *f = test_mission_fleet(&p, m, &v, &w.env);
    ENSURE(f);
    gnc_pilot_set_seed(&p, 0); /* the fleet steps nothing before this */
    gnc_contact_watch cw;
    gnc_contact_watch_init(&cw);
    int found = 0;
    for (uint64_t n = 0; n < 3000 && !found;) {
        ENSURE(eng_fleet_step(f) == 0);
        n++;
        gnc_contact_watch_step(&cw, &p, &v, &eng_fleet_states(f)[0], &w.env, (double)n * 0.01);
        gnc_event e;
        while (gnc_pilot_next_event(&p, &e))
            if (!found && strcmp(e.kind, "collision") == 0) {
                *out = e;
                found = 1;
            }
    }
    eng_fleet_destroy(f);
    gnc_pilot_free(&p);
    wld_close(&w);
    ENSURE(found);
    return 0;
}

static int test_window_collision(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(COLLIDE, strlen(COLLIDE), "collide.mission", &m, &ge) == 0);
    gnc_event ref;
    ENSURE(headless_collision(&m, &ref) == 0);
    ui_def d = ui_default_def();
    d.world = "sea";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 20; /* the frames see every event (the report keeps the last
                          UI_MISSION_RECENT, 64) */
    d.mission = &m;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    static ui_mission_report r;
    gnc_event first;
    int found = 0;
    const double t_end = wall_s() + 60;
    while (!found && wall_s() < t_end) {
        ui_pump(a);
        ui_frame(a);
        ui_mission_get(a, &r);
        for (int i = 0; i < r.recent_count && !found; i++)
            if (strcmp(r.recent[i].kind, "collision") == 0) {
                first = r.recent[i];
                found = 1;
            }
        if (r.done)
            break;
        sleep_ms(5);
    }
    ui_destroy(a);
    gnc_mission_free(&m);
    ENSURE(found);
    const gnc_event *e = &first;
    if (e->t != ref.t || strcmp(e->detail, ref.detail) != 0) {
        fprintf(stderr, "window: t %.17g '%s'; mission run: t %.17g '%s'\n", e->t, e->detail,
                ref.t, ref.detail);
        return 1;
    }
    ENSURE(strstr(e->detail, "mine (line 5)") != NULL);
    return 0;
}

/* With a mission the autopilot is told of a fault key, as of a mission's
 * fault item: a `fault` event, and the reaction (the stern planes held:
 * the bow planes take depth; the depth gauge lost: the emergency plan). */
static const char DIVE[] = "# auvsim mission 1\n"
                           "start x=0 y=0 z=5 psi=0 u=1.5\n"
                           "speed 1.5\n"
                           "goto x=400 y=0 z=15\n";

static int event_with(const ui_mission_report *r, const char *kind, const char *text)
{
    for (int i = 0; i < r->recent_count; i++)
        if (strcmp(r->recent[i].kind, kind) == 0 && strstr(r->recent[i].detail, text))
            return 1;
    return 0;
}

static int test_fault_key_mission(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(DIVE, strlen(DIVE), "dive.mission", &m, &ge) == 0);
    ui_def d = ui_default_def();
    d.world = "sea";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 20;
    d.mission = &m;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    static ui_mission_report r;
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 2);
    press(a, 'f');
    press(a, '2');
    ENSURE(strstr(ui_status(a), "told to the autopilot") != NULL);
    FRAMES_UNTIL(a, (ui_mission_get(a, &r), event_with(&r, "fault", "stern_jam (struck from the window)")));
    ENSURE(event_with(&r, "fault", "stern_jam (struck from the window)"));
    ENSURE(ui_snapshot(a)->faults.struck == 1u << DYN_FAULT_STERN_JAM);
    press(a, 'f');
    press(a, 'd');
    FRAMES_UNTIL(a, (ui_mission_get(a, &r), event_with(&r, "replan", "")));
    ENSURE(event_with(&r, "fault", "depth_dropout (struck from the window)"));
    ENSURE(event_with(&r, "abort", "fault depth_dropout (struck from the window)"));
    ENSURE(event_with(&r, "replan", "emergency plan"));
    ui_destroy(a);
    gnc_mission_free(&m);
    return 0;
}

/* The sensor_fault lines: the mission's sensor names (one table, in
 * dynamics), their rates, the writer's line read back exactly, every
 * mistake a file:line error; nothing applied by the player. */
static int test_tape_sensor_fault_lines(void)
{
    for (int k = DYN_FAULT_KIND_COUNT; k < GNC_FAULT_KIND_COUNT; k++)
        ENSURE(strcmp(dyn_sensor_fault_name(k - DYN_FAULT_KIND_COUNT),
                      gnc_fault_kind_name((gnc_fault_kind)k)) == 0);
    ENSURE(strcmp(gnc_fault_kind_name(GNC_FAULT_KIND_COUNT), "?") == 0);
    static const char ok[] = "init u=1\n2 sensor_fault kind=depth_dropout\n3 sensor_fault "
                             "kind=compass_drift rate=0.5\n3 rudder=2\n";
    dyn_tape t;
    dyn_error de;
    ENSURE(dyn_tape_parse(ok, strlen(ok), "s.tape", &t, &de) == 0);
    ENSURE(t.sensor_fault_count == 2 && t.fault_count == 0 && t.event_count == 1);
    ENSURE(t.sensor_faults[0].kind == 0 && t.sensor_faults[0].line == 2 && t.sensor_faults[0].t == 2);
    ENSURE(t.sensor_faults[1].kind == 3 && t.sensor_faults[1].value == 0.5 * DYN_DEG);
    dyn_tape_player p;
    dyn_tape_player_init(&p, &t);
    int first = -1;
    ENSURE(dyn_tape_player_sensor_faults(&p, 1.99, 0.01, &first) == 0);
    ENSURE(dyn_tape_player_sensor_faults(&p, 3.0, 0.01, &first) == 2 && first == 0);
    dyn_tape_free(&t);
    char path[512];
    snprintf(path, sizeof path, "%s/sensor.tape", test_tmp_dir());
    dyn_tape_writer w;
    const dyn_state init = dyn_state_zero();
    ENSURE(dyn_tape_writer_open(&w, path, "v", &init, &de) == 0);
    ENSURE(dyn_tape_writer_sensor_fault(&w, 1.5, 4, 0) == 0);
    ENSURE(dyn_tape_writer_sensor_fault(&w, 2.5, 3, -0.25 * DYN_DEG) == 0);
    ENSURE(dyn_tape_writer_sensor_fault(&w, 2.5, 6, 0) == -1);
    ENSURE(dyn_tape_writer_close(&w, 4) == 0);
    ENSURE(contains(path, "\n1.5 sensor_fault kind=altimeter_dropout\n2.5 sensor_fault "
                          "kind=compass_drift rate=-0.25\nend 4\n"));
    ENSURE(dyn_tape_load(path, &t, &de) == 0);
    ENSURE(t.sensor_fault_count == 2 && t.sensor_faults[1].value == -0.25 * DYN_DEG);
    dyn_tape_free(&t);
    static const struct {
        const char *line, *msg;
    } bad[] = {
        {"5 sensor_fault", "s.tape:3: sensor_fault: kind= is required (depth_dropout"},
        {"5 sensor_fault kind=stern_jam", "s.tape:3: sensor_fault: kind='stern_jam': unknown"},
        {"5 sensor_fault kind=depth_drift", "s.tape:3: sensor_fault: depth_drift needs rate="},
        {"5 sensor_fault kind=sonar_dropout rate=1", "s.tape:3: sensor_fault: sonar_dropout takes no rate="},
        {"5 sensor_fault kind=depth_drift rate=nan", "s.tape:3: sensor_fault: rate: 'nan' is not a finite"},
        {"5 sensor_fault kind=depth_dropout at=3", "s.tape:3: sensor_fault: unknown key 'at'"},
        {"1 sensor_fault kind=depth_dropout", "s.tape:3: time 1 is before 2 on line 2"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[200];
        snprintf(text, sizeof text, "init u=1\n2 rudder=1\n%s\n", bad[i].line);
        if (dyn_tape_parse(text, strlen(text), "s.tape", &t, &de) == 0 ||
            strncmp(de.msg, bad[i].msg, strlen(bad[i].msg)) != 0) {
            fprintf(stderr, "'%s': got '%s', want '%s...'\n", bad[i].line, de.msg, bad[i].msg);
            return 1;
        }
    }
    return 0;
}

/* A survey of short lines at a time scale of 1000, the window drawing a
 * frame only every 2 s: dozens of events come between two frames. The
 * report keeps UI_MISSION_RECENT (64) of them, so every event reaches the
 * window (it kept 8 and dropped the rest before any panel drew them), and
 * the Mission panel says how many there were with none lost. */
static const char SURVEY[] = "# auvsim mission 1\n"
                             "start x=0 y=0 z=10 psi=0 u=1.5\n"
                             "speed 1.5\n"
                             "radius 4\n"
                             "limits max_time=900\n"
                             "survey x=20 y=0 length=15 width=90 spacing=10 heading=0 z=10\n"
                             "surface\n";

static int test_mission_events_kept(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(SURVEY, strlen(SURVEY), "survey.mission", &m, &ge) == 0);
    ui_def d = ui_default_def();
    d.world = "sea";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 1000;
    d.mission = &m;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    static ui_mission_report r;
    long seen = 0, most = 0;
    static char text[8192];
    const double t_end = wall_s() + 120;
    for (;;) {
        ui_pump(a);
        ENSURE(ui_frame(a) == 0);
        ENSURE(ui_mission_get(a, &r));
        const long fresh = r.events_total - seen;
        most = fresh > most ? fresh : most;
        /* Every event since the last frame is among those kept. */
        ENSURE(fresh <= r.recent_count);
        seen = r.events_total;
        if (r.done || wall_s() > t_end)
            break;
        sleep_ms(2000);
    }
    ui_mission_panel_text(a, text, sizeof text);
    ui_destroy(a);
    gnc_mission_free(&m);
    printf("  %ld events, at most %ld between two frames\n", r.events_total, most);
    ENSURE(r.done);
    ENSURE(most > 8); /* more than the 8 the report kept before */
    char want[64];
    snprintf(want, sizeof want, "Events\t%ld (the last below)\n", r.events_total);
    ENSURE(strstr(text, want) != NULL);
    return 0;
}

/* Signed angles as the panels print them (roll, pitch, the fins, rates):
 * what rounds to zero reads 0.0, never -0.0 or +0.0; a heading of -0 reads
 * 0.0 too. */
static int test_signed_angles(void)
{
    static const struct {
        double deg;
        int decimals;
        const char *want;
    } cases[] = {
        {-0.01, 1, "0.0"}, {-0.0, 1, "0.0"},  {0.0, 1, "0.0"},   {0.04, 1, "0.0"},
        {-0.06, 1, "-0.1"}, {3.5, 1, "+3.5"}, {-12.25, 2, "-12.25"}, {-0.004, 2, "0.00"},
        {-0.4, 0, "0"},     {-0.6, 0, "-1"},  {90, 0, "+90"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char b[32];
        ui_signed_deg(cases[i].deg * DYN_DEG, cases[i].decimals, b, sizeof b);
        if (strcmp(b, cases[i].want) != 0) {
            fprintf(stderr, "%g deg, %d decimals: '%s', want '%s'\n", cases[i].deg,
                    cases[i].decimals, b, cases[i].want);
            return 1;
        }
    }
    char b[32];
    snprintf(b, sizeof b, "%.1f", ui_heading_deg(-0.0));
    ENSURE(strcmp(b, "0.0") == 0);
    return 0;
}

/* A mission flown in the window and recorded: F then 2 jams the stern
 * planes where they are while the autopilot flies (it is told, and the
 * bow planes take depth), then F D drops the depth gauge (the emergency
 * plan). The tape holds the autopilot's commands, the fault line and a
 * sensor_fault line; replayed without the mission it gives the flight bit
 * for bit in every mode, with the same hold in force. */
static int test_fault_key_mission_recorded(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(DIVE, strlen(DIVE), "dive.mission", &m, &ge) == 0);
    char tape[512];
    snprintf(tape, sizeof tape, "%s/fault-key-mission.tape", test_tmp_dir());
    ui_def d = ui_default_def();
    d.world = "sea";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 20;
    d.mission = &m;
    d.record_path = tape;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    static ui_mission_report r;
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 3);
    press(a, 'f');
    press(a, '2');
    ENSURE(strstr(ui_status(a), "(on the tape)") && strstr(ui_status(a), "told to the autopilot"));
    FRAMES_UNTIL(a, ui_snapshot(a)->faults.struck != 0);
    const double held = ui_snapshot(a)->faults.hold[DYN_ACT_STERN];
    FRAMES_UNTIL(a, (ui_mission_get(a, &r), event_with(&r, "fault", "stern_jam (struck from the window)")));
    ENSURE(event_with(&r, "fault", "stern_jam (struck from the window)"));
    const double t_struck = ui_snapshot(a)->t;
    FRAMES_UNTIL(a, ui_snapshot(a)->t > t_struck + 4); /* the autopilot flies on the bow planes */
    /* Then the depth gauge (F D): the autopilot's sensors, a sensor_fault
     * line on the tape; the emergency plan's commands are on it too. */
    press(a, 'f');
    press(a, 'd');
    ENSURE(strstr(ui_status(a), "on the tape as a sensor_fault line") != NULL);
    /* Both events are waited for: under load one frame can fly seconds of
     * mission time, so the replan may be seen on the frame that logs the fault. */
    FRAMES_UNTIL(a, (ui_mission_get(a, &r),
                     event_with(&r, "replan", "emergency plan") &&
                         event_with(&r, "fault", "depth_dropout (struck from the window)")));
    if (!event_with(&r, "fault", "depth_dropout (struck from the window)")) {
        for (int i = 0; i < r.recent_count; i++)
            fprintf(stderr, "event %d: %s %s\n", i, r.recent[i].kind, r.recent[i].detail);
    }
    ENSURE(event_with(&r, "fault", "depth_dropout (struck from the window)"));
    const double t_sensor = ui_snapshot(a)->t;
    FRAMES_UNTIL(a, ui_snapshot(a)->t > t_sensor + 2);
    press(a, ' ');
    FRAMES_UNTIL(a, ui_snapshot(a)->paused);
    ENSURE(ui_snapshot(a)->paused);
    const dyn_state flown = ui_snapshot(a)->state;
    ENSURE(ui_snapshot(a)->cmd.act[DYN_ACT_STERN] == held);
    ui_destroy(a);
    gnc_mission_free(&m);
    ENSURE(contains(tape, " fault kind=stern_jam angle="));
    ENSURE(contains(tape, " sensor_fault kind=depth_dropout\n"));
    dyn_tape tp;
    dyn_error de;
    ENSURE(dyn_tape_load(tape, &tp, &de) == 0);
    ENSURE(tp.sensor_fault_count == 1 && tp.sensor_faults[0].kind == 0);
    ENSURE(tp.sensor_faults[0].t > t_struck && tp.sensor_faults[0].t <= t_sensor);
    dyn_tape_free(&tp);
    const struct {
        eng_mode m;
        int w;
    } modes[] = {{ENG_MODE_SERIAL, 0}, {ENG_MODE_EQUATIONS, 6}, {ENG_MODE_FLEET, 2}};
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        dyn_state got;
        dyn_faults f;
        ENSURE(replay_in(tape, "sea", modes[i].m, modes[i].w, &got, &f, NULL) == 0);
        ENSURE(f.struck == 1u << DYN_FAULT_STERN_JAM && f.hold[DYN_ACT_STERN] == held);
        if (memcmp(&got, &flown, sizeof got) != 0) {
            fprintf(stderr, "%s, %d workers: replay at x %.17g z %.17g, flown %.17g %.17g\n",
                    eng_mode_name(modes[i].m), modes[i].w, got.pos[0], got.pos[2], flown.pos[0],
                    flown.pos[2]);
            return 1;
        }
    }
    return 0;
}

/* A mission flown in the window and recorded, a fin jammed (F 2) and the
 * depth gauge dropped (F D); then Stop and Record again: the new tape
 * starts with both in force, the jam as a fault line and the gauge as a
 * sensor_fault line at 0 (it had neither sensor_fault line before), and it
 * replays the flight since the second Record bit for bit, with the same
 * faults in force at its end. */
static int test_record_keeps_sensor_faults(void)
{
    static gnc_mission m;
    gnc_error ge;
    ENSURE(gnc_mission_parse(DIVE, strlen(DIVE), "dive.mission", &m, &ge) == 0);
    char tape[512];
    snprintf(tape, sizeof tape, "%s/record-again.tape", test_tmp_dir());
    ui_def d = ui_default_def();
    d.world = "sea";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 20;
    d.mission = &m;
    d.record_path = tape;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 2);
    press(a, 'f');
    press(a, '2');
    FRAMES_UNTIL(a, ui_snapshot(a)->faults.struck != 0);
    press(a, 'f');
    press(a, 'd');
    FRAMES_UNTIL(a, ui_snapshot(a)->sensor_faults.struck != 0);
    ENSURE(ui_snapshot(a)->sensor_faults.struck == 1u << 0); /* depth_dropout */
    char text[1024];
    ui_faults_text(a, text, sizeof text);
    ENSURE(strstr(text, "FAULTS  stern_jam ") && strstr(text, "SENSOR FAULTS  depth_dropout\n"));
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 4);
    press(a, 'r'); /* Stop: the first tape closed */
    ENSURE(strstr(ui_status(a), "recorded ") != NULL);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.5);
    press(a, 'r'); /* Record: a new tape, over the first */
    ENSURE(strstr(ui_status(a), "recording to ") != NULL);
    const dyn_state from = ui_snapshot(a)->state; /* the state the new tape starts from */
    const double held = ui_snapshot(a)->faults.hold[DYN_ACT_STERN];
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 2);
    press(a, ' ');
    FRAMES_UNTIL(a, ui_snapshot(a)->paused);
    ENSURE(ui_snapshot(a)->paused);
    const dyn_state flown = ui_snapshot(a)->state;
    ENSURE(ui_snapshot(a)->sensor_faults.struck == 1u << 0);
    ui_destroy(a);
    gnc_mission_free(&m);
    if (!contains(tape, "\n0 fault kind=stern_jam angle=") ||
        !contains(tape, "\n0 sensor_fault kind=depth_dropout\n")) {
        fprintf(stderr, "%s does not start with the faults in force\n", tape);
        return 1;
    }
    dyn_tape tp;
    dyn_error de;
    ENSURE(dyn_tape_load(tape, &tp, &de) == 0);
    ENSURE(tp.sensor_fault_count == 1 && tp.sensor_faults[0].t == 0);
    /* Its init line is that state, bit for bit (the quaternion's too). */
    ENSURE(memcmp(&tp.init, &from, sizeof from) == 0);
    dyn_tape_free(&tp);
    dyn_state got;
    dyn_faults f;
    dyn_sensor_faults sf;
    ENSURE(replay_in(tape, "sea", ENG_MODE_SERIAL, 0, &got, &f, &sf) == 0);
    ENSURE(f.struck == 1u << DYN_FAULT_STERN_JAM && f.hold[DYN_ACT_STERN] == held);
    ENSURE(sf.struck == 1u << 0);
    if (memcmp(&got, &flown, sizeof got) != 0) {
        const double *g = (const double *)&got, *w = (const double *)&flown;
        for (size_t i = 0; i < sizeof got / sizeof *g; i++)
            if (memcmp(&g[i], &w[i], sizeof *g) != 0)
                fprintf(stderr, "state[%zu]: replay %.17g, flown %.17g\n", i, g[i], w[i]);
        return 1;
    }
    return 0;
}

/* A tape with a sensor_fault line at 1.5 s played in the window (pilot
 * --tape, and Play again): the status line and the faults panel show it
 * once the replay reaches it and not before, marked as recorded and not
 * applied; and nothing is applied (the tape without the line ends in the
 * same state, bit for bit). */
static const char SENSOR_TAPE[] = "init u=1.5 rpm=600\n1 rudder=3\n"
                                  "1.5 sensor_fault kind=compass_drift rate=0.5\n"
                                  "2 stern=-2\nend 2.5\n";

static int test_replay_shows_sensor_faults(void)
{
    char tape[512], plain[512];
    snprintf(tape, sizeof tape, "%s/replay-sensor.tape", test_tmp_dir());
    snprintf(plain, sizeof plain, "%s/replay-plain.tape", test_tmp_dir());
    FILE *f = fopen(tape, "w");
    ENSURE(f && fputs(SENSOR_TAPE, f) >= 0 && fclose(f) == 0);
    f = fopen(plain, "w");
    ENSURE(f && fputs("init u=1.5 rpm=600\n1 rudder=3\n2 stern=-2\nend 2.5\n", f) >= 0 &&
           fclose(f) == 0);
    ui_def d = ui_default_def();
    d.world = "pool";
    d.width = 640;
    d.height = 480;
    d.window = false;
    d.threaded = false;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.time_scale = 2;
    d.tape_path = tape;
    d.effects = 0;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    ENSURE(a);
    char text[1024];
    for (int round = 0; round < 2; round++) {
        ENSURE(ui_playing(a));
        FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.5);
        const eng_snapshot *s = ui_snapshot(a);
        ENSURE(s->t < 1.5 && s->sensor_faults.struck == 0);
        ui_faults_text(a, text, sizeof text);
        ENSURE(strstr(text, "SENSOR") == NULL);
        FRAMES_UNTIL(a, ui_snapshot(a)->sensor_faults.struck != 0);
        s = ui_snapshot(a);
        ENSURE(s->sensor_faults.struck == 1u << 3 && s->t >= 1.5 - 1e-9); /* compass_drift */
        ENSURE(s->sensor_faults.rate[3] == 0.5 * DYN_DEG);
        if (!strstr(ui_status(a), "tape line 3: sensor fault compass_drift at 1.5 s of the "
                                  "recorded flight (shown, not applied)")) {
            fprintf(stderr, "status: '%s'\n", ui_status(a));
            return 1;
        }
        ui_faults_text(a, text, sizeof text);
        if (!strstr(text, "SENSOR FAULTS  compass_drift 0.5 deg/s  (recorded, not applied)\n")) {
            fprintf(stderr, "faults panel: '%s'\n", text);
            return 1;
        }
        ENSURE(ui_snapshot(a)->faults.struck == 0); /* nothing held */
        if (round == 0) {
            press(a, 'p'); /* the window's Play: from the start again */
            ENSURE(strstr(ui_status(a), "playing ") != NULL);
            ENSURE(ui_snapshot(a)->sensor_faults.struck == 0);
        }
    }
    ui_destroy(a);
    dyn_state with, without;
    dyn_faults fw, fo;
    dyn_sensor_faults sw, so;
    ENSURE(replay_in(tape, "pool", ENG_MODE_SERIAL, 0, &with, &fw, &sw) == 0);
    ENSURE(replay_in(plain, "pool", ENG_MODE_SERIAL, 0, &without, &fo, &so) == 0);
    ENSURE(sw.struck == 1u << 3 && so.struck == 0);
    ENSURE(memcmp(&with, &without, sizeof with) == 0);
    return 0;
}

const test_case test_ui_faults_cases[] = {
    {"fault_key_mission", test_fault_key_mission},
    {"tape_fault_lines", test_tape_fault_lines},
    {"fault_key_recorded", test_fault_key_recorded},
    {"window_collision", test_window_collision},
    {"fault_key_mission_recorded", test_fault_key_mission_recorded},
    {"tape_sensor_fault_lines", test_tape_sensor_fault_lines},
    {"mission_events_kept", test_mission_events_kept},
    {"signed_angles", test_signed_angles},
    {"record_keeps_sensor_faults", test_record_keeps_sensor_faults},
    {"replay_shows_sensor_faults", test_replay_shows_sensor_faults},
    {NULL, NULL},
};
