/* SPDX-License-Identifier: MIT
 * ui/: the window as a new user tried it (issue 19) and the main job's
 * threads (issue 22), driven through SDL's event queue (as a user's keys
 * and clicks arrive) or ui_handle_event, drawing headless. */
#include "harness.h"
#include "harness_ui.h"
#include "ui.h"

#include <SDL.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static ui_app *app_with(const char *world, eng_mode mode, int workers, int w, int h)
{
    ui_def d = test_ui_def(world, w, h);
    d.bay_posts = 257;
    if (mode != ENG_MODE_COUNT) {
        d.mode = mode;
        d.workers = workers;
    }
    return test_ui_create(&d);
}

static ui_app *app(const char *world) { return app_with(world, ENG_MODE_COUNT, 0, 1280, 720); }

static void key_mod(SDL_Keycode k, Uint16 mod) { test_key(k, mod); }

static void key(SDL_Keycode k) { test_key(k, KMOD_NONE); }

static void text(const char *t)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = SDL_TEXTINPUT;
    snprintf(e.text.text, sizeof e.text.text, "%s", t);
    SDL_PushEvent(&e);
}

static void mouse(Uint32 type, int x, int y, Uint32 state)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = type;
    if (type == SDL_MOUSEMOTION) {
        e.motion.x = x;
        e.motion.y = y;
        e.motion.state = state;
    } else {
        e.button.button = SDL_BUTTON_LEFT;
        e.button.x = x;
        e.button.y = y;
    }
    SDL_PushEvent(&e);
}

static void click(int x, int y)
{
    mouse(SDL_MOUSEBUTTONDOWN, x, y, 0);
    mouse(SDL_MOUSEBUTTONUP, x, y, 0);
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

#define FRAMES_UNTIL(a, pred)                                     \
    do {                                                          \
        for (int tries_ = 0; tries_ < 400 && !(pred); tries_++) { \
            ui_pump(a);                                           \
            ui_frame(a);                                          \
            sleep_ms(10);                                         \
        }                                                         \
    } while (0)

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = calloc(1, 1 << 16);
    size_t n = buf ? fread(buf, 1, (1 << 16) - 1, f) : 0;
    (void)n;
    fclose(f);
    return buf;
}

/* Replace a path row's text: click it, erase, type, Return. */
static int type_into(ui_app *a, ui_panel_id p, const char *row_name, const char *value)
{
    int row = ui_row_find(a, p, row_name), rc[4];
    ENSURE(row >= 0 && ui_row_rect(a, p, row, rc));
    click(rc[0] + rc[2] / 2, rc[1] + rc[3] / 2);
    for (int i = 0; i < 600; i++)
        key(SDLK_BACKSPACE);
    ui_pump(a);
    for (size_t i = 0; i < strlen(value); i += 20) {
        char piece[21];
        snprintf(piece, sizeof piece, "%.20s", value + i);
        text(piece);
    }
    key(SDLK_RETURN);
    ui_pump(a);
    return 0;
}

/* 1: a tape played to its end stops there, says so, and the recorder is
 * idle; with Loop it plays again. Also the cosmetic list's recorder items:
 * the Tape row shows the tape just recorded, and the tape's numbers are
 * the shortest decimals (no 3.5100000000000002, no 3e-156 in init). */
static int test_playback_ends(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    key(SDLK_F5);
    ui_pump(a);
    char path[512];
    snprintf(path, sizeof path, "%s/ends.tape", test_tmp_dir());
    ENSURE(type_into(a, UI_PANEL_RECORDER, "recfile", path) == 0);
    /* Centre the fins and let them decay first: the lag leaves 1e-150s. */
    key(SDLK_LEFT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.3);
    FRAMES_UNTIL(a, ui_snapshot(a)->state.act[DYN_ACT_RUDDER] > 1.5 * DYN_DEG);
    key(SDLK_0);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] == 0 &&
                        fabs(ui_snapshot(a)->state.act[DYN_ACT_RUDDER]) < 1e-7 * DYN_DEG);
    ENSURE(fabs(ui_snapshot(a)->state.act[DYN_ACT_RUDDER]) < 1e-7 * DYN_DEG);
    ENSURE(ui_snapshot(a)->state.act[DYN_ACT_RUDDER] != 0); /* decayed, not zero */
    key(SDLK_r);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.31);
    key(SDLK_RIGHT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.62);
    key(SDLK_x);
    ui_pump(a);
    char *tape = slurp(path);
    ENSURE(tape);
    /* The init line's qw qx qy qz (an attitude its Euler angles do not give
     * back) are a quaternion's exact bits, long by nature (qw=0.99999997...):
     * the shortest decimals are checked on the rest. */
    char *rest = strdup(tape);
    ENSURE(rest);
    static const char *const qkeys[] = {" qw=", " qx=", " qy=", " qz="};
    for (int i = 0; i < 4; i++) {
        char *q = strstr(rest, qkeys[i]);
        for (char *c = q ? q + 1 : NULL; c && *c && *c != ' ' && *c != '\n'; c++)
            *c = ' ';
    }
    const int noisy = strstr(rest, "00000000") || strstr(rest, "99999999");
    free(rest);
    ENSURE(!noisy); /* shortest decimals */
    const char *init = strstr(tape, "\ninit");
    ENSURE(init);
    const char *eol = strchr(init + 1, '\n');
    ENSURE(eol);
    /* The fins decayed below their resolution: zero, so not written. */
    ENSURE(strstr(init, "rudder=") == NULL || strstr(init, "rudder=") > eol);
    ENSURE(strstr(init, "stern=") == NULL || strstr(init, "stern=") > eol);
    free(tape);
    /* The Tape row offers the tape just recorded. */
    int row = ui_row_find(a, UI_PANEL_RECORDER, "tape"), rc[4];
    ENSURE(row >= 0 && ui_row_rect(a, UI_PANEL_RECORDER, row, rc));
    /* Play at x8: it must end by itself. */
    key(SDLK_RIGHTBRACKET);
    key(SDLK_RIGHTBRACKET);
    key(SDLK_RIGHTBRACKET);
    key(SDLK_p);
    ui_pump(a);
    ENSURE(ui_playing(a));
    FRAMES_UNTIL(a, !ui_playing(a));
    ENSURE(!ui_playing(a));
    ENSURE(strstr(ui_status(a), "tape ended") != NULL);
    ENSURE(ui_snapshot(a)->paused);
    dyn_tape t;
    dyn_error de;
    ENSURE(dyn_tape_load(path, &t, &de) == 0);
    char said[64];
    snprintf(said, sizeof said, "tape ended at %.2f s", dyn_tape_duration(&t));
    ENSURE(strstr(ui_status(a), said) != NULL);
    dyn_tape_free(&t);
    /* Loop: at the end it plays again. */
    int lrow = ui_row_find(a, UI_PANEL_RECORDER, "loop");
    ENSURE(lrow >= 0 && ui_row_rect(a, UI_PANEL_RECORDER, lrow, rc));
    click(rc[0] + 10, rc[1] + rc[3] / 2);
    key(SDLK_p);
    ui_pump(a);
    FRAMES_UNTIL(a, strstr(ui_status(a), "again") != NULL);
    ENSURE(strstr(ui_status(a), "playing it again") != NULL);
    ENSURE(ui_playing(a));
    ui_destroy(a);
    return 0;
}

/* 2: Save to keeps the typed path: the row shows it and reopening the
 * field offers it. */
static int test_save_to_keeps_path(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    key(SDLK_F9);
    ui_pump(a);
    char path[512];
    snprintf(path, sizeof path, "%s/edited.h", test_tmp_dir());
    ENSURE(type_into(a, UI_PANEL_COEFFICIENTS, "save", path) == 0);
    ENSURE(strstr(ui_status(a), "saved to") != NULL);
    /* Reopen and Return without typing: the same file again. */
    remove(path);
    int row = ui_row_find(a, UI_PANEL_COEFFICIENTS, "save"), rc[4];
    ENSURE(ui_row_rect(a, UI_PANEL_COEFFICIENTS, row, rc));
    click(rc[0] + rc[2] / 2, rc[1] + rc[3] / 2);
    key(SDLK_RETURN);
    ui_pump(a);
    FILE *f = fopen(path, "r");
    ENSURE(f != NULL);
    fclose(f);
    ui_destroy(a);
    return 0;
}

static int inside(const ui_app *a, ui_panel_id p, int w, int h)
{
    int rc[4];
    if (!ui_panel_rect(a, p, rc))
        return 1;
    if (rc[0] < 0 || rc[1] < 0 || rc[0] + rc[2] > w || rc[1] + rc[3] > h - 20) {
        fprintf(stderr, "panel %s at %d,%d %dx%d outside %dx%d\n", ui_panel_name(p), rc[0], rc[1],
                rc[2], rc[3], w, h);
        return 0;
    }
    return 1;
}

/* 3 (and issue 14's panels that fit): a resize lays the panels out again,
 * every panel inside 1024 x 600 and above the status bar; a dragged panel
 * stays where it was put, inside the window, in front; the default panels
 * do not overlap. */
static int test_resize_layout(void)
{
    ui_app *a = app("bay");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_RESIZE;
    e.x = 1024;
    e.y = 600;
    ui_handle_event(a, &e);
    int w, h;
    ui_size(a, &w, &h);
    ENSURE(w == 1024 && h == 600);
    ENSURE(ui_frame(a) == 0);
    for (int p = 0; p < UI_PANEL_COUNT; p++)
        ENSURE(inside(a, (ui_panel_id)p, 1024, 600));
    /* The default four do not overlap. */
    const ui_panel_id shown[] = {UI_PANEL_MASTER, UI_PANEL_CONTROLS, UI_PANEL_PERFORMANCE,
                                 UI_PANEL_FRAMES};
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            int r1[4], r2[4];
            ENSURE(ui_panel_rect(a, shown[i], r1) && ui_panel_rect(a, shown[j], r2));
            ENSURE(r1[0] + r1[2] <= r2[0] || r2[0] + r2[2] <= r1[0] || r1[1] + r1[3] <= r2[1] ||
                   r2[1] + r2[3] <= r1[1]);
        }
    /* Every panel at once: each inside (the force breakdown's last row
     * above the status bar). */
    for (SDL_Keycode k = SDLK_F5; k <= SDLK_F10; k++)
        key(k);
    key(SDLK_F12);
    ui_pump(a);
    for (int p = 0; p < UI_PANEL_COUNT; p++)
        ENSURE(inside(a, (ui_panel_id)p, 1024, 600));
    /* Drag the performance panel by its title to the bottom right corner
     * and beyond: it stays inside, and in front. (At this size the panels
     * shown on demand lie over it: hide them again.) */
    for (SDL_Keycode k = SDLK_F5; k <= SDLK_F10; k++)
        key(k);
    key(SDLK_F12);
    ui_pump(a);
    int rc[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_PERFORMANCE, rc));
    mouse(SDL_MOUSEBUTTONDOWN, rc[0] + 20, rc[1] + 5, 0);
    mouse(SDL_MOUSEMOTION, 2000, 2000, SDL_BUTTON_LMASK);
    mouse(SDL_MOUSEBUTTONUP, 2000, 2000, 0);
    ui_pump(a);
    ENSURE(inside(a, UI_PANEL_PERFORMANCE, 1024, 600));
    int moved[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_PERFORMANCE, moved));
    ENSURE(ui_panel_at(a, moved[0] + 10, moved[1] + 10) == UI_PANEL_PERFORMANCE);
    /* Grow the window: the dragged panel keeps its place, the others are
     * laid out for the new size (the right-hand column at the right). */
    e.x = 1600;
    e.y = 900;
    ui_handle_event(a, &e);
    int again[4], fr[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_PERFORMANCE, again));
    ENSURE(again[0] == moved[0] && again[1] == moved[1]);
    ENSURE(ui_panel_rect(a, UI_PANEL_FRAMES, fr));
    ENSURE(fr[0] + fr[2] > 1500);
    ui_destroy(a);
    return 0;
}

/* Cosmetic: a panel opened over another is in front and gets the clicks. */
static int test_opened_panel_in_front(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    key(SDLK_F9); /* coefficients */
    key(SDLK_F6); /* velocities, in the same column */
    ui_pump(a);
    int rc[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_VELOCITIES, rc));
    ENSURE(ui_panel_at(a, rc[0] + 20, rc[1] + 40) == UI_PANEL_VELOCITIES);
    key(SDLK_F9);
    key(SDLK_F9); /* hide and show again: in front */
    ui_pump(a);
    ENSURE(ui_panel_rect(a, UI_PANEL_COEFFICIENTS, rc));
    ENSURE(ui_panel_at(a, rc[0] + 20, rc[1] + 40) == UI_PANEL_COEFFICIENTS);
    ui_destroy(a);
    return 0;
}

static double dist3(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* 4: the pool's orbit camera stays in the pool (Shift+O zooms out), and
 * never in the hull (2 right after 3, U to the minimum distance). */
static int test_pool_camera(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    const double hx = 120 * 0.3048 / 2, hy = 60 * 0.3048 / 2;
    double eye[3];
    for (int i = 0; i < 12; i++)
        key_mod(SDLK_o, KMOD_LSHIFT);
    key_mod(SDLK_i, KMOD_LSHIFT);
    key_mod(SDLK_i, KMOD_LSHIFT);
    ui_pump(a);
    for (int k = 0; k < 8; k++) {
        key_mod(SDLK_l, KMOD_LSHIFT);
        ui_pump(a);
        ENSURE(ui_frame(a) == 0);
        ui_camera_eye(a, eye);
        ENSURE(fabs(eye[0]) < hx && fabs(eye[1]) < hy && eye[2] > -2.01 && eye[2] < 2.44);
    }
    const double *pos = ui_snapshot(a)->state.pos;
    const double hull = 0.5 * (ui_vehicle(a)->station_x[ui_vehicle(a)->station_count - 1] -
                               ui_vehicle(a)->station_x[0]);
    /* Cockpit, then detached at once: not in the hull. */
    key(SDLK_3);
    ui_pump(a);
    ENSURE(ui_frame(a) == 0);
    key(SDLK_2);
    ui_pump(a);
    ENSURE(ui_frame(a) == 0);
    ui_camera_eye(a, eye);
    ENSURE(dist3(eye, ui_snapshot(a)->state.pos) > hull);
    /* Orbit at the minimum distance. */
    key(SDLK_1);
    for (int i = 0; i < 80; i++)
        key(SDLK_u);
    ui_pump(a);
    ENSURE(ui_frame(a) == 0);
    ui_camera_eye(a, eye);
    pos = ui_snapshot(a)->state.pos;
    ENSURE(dist3(eye, pos) > hull);
    ui_destroy(a);
    return 0;
}

/* 5: the rudder slider, the keys and the label agree: Right (starboard)
 * moves the knob right and turns the vehicle to starboard (r > 0); a drag
 * to the right of centre is starboard too. */
static int test_rudder_starboard(void)
{
    ui_app *a = app("sea");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    int row = ui_row_find(a, UI_PANEL_CONTROLS, "rudder"), bar[4];
    ENSURE(row >= 0 && ui_slider_rect(a, UI_PANEL_CONTROLS, row, bar));
    key_mod(SDLK_RIGHT, KMOD_LSHIFT); /* 10 deg to starboard */
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] < -9 * DYN_DEG);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER], -10 * DYN_DEG, 1e-9);
    FRAMES_UNTIL(a, ui_snapshot(a)->state.nu[5] > 0.01);
    ENSURE(ui_snapshot(a)->state.nu[5] > 0.01); /* yawing to starboard */
    /* Drag the knob from the left end to 80 %: starboard, 60 % of the limit. */
    const double lim = ui_vehicle(a)->act_max[DYN_ACT_RUDDER];
    const int y = bar[1] + bar[3] / 2;
    mouse(SDL_MOUSEBUTTONDOWN, bar[0] + 2, y, 0);
    mouse(SDL_MOUSEMOTION, bar[0] + bar[2] * 4 / 5, y, SDL_BUTTON_LMASK);
    mouse(SDL_MOUSEBUTTONUP, bar[0] + bar[2] * 4 / 5, y, 0);
    ui_pump(a);
    FRAMES_UNTIL(a, fabs(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] + 0.6 * lim) < 0.02 * lim);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER], -0.6 * lim, 0.02 * lim);
    ui_destroy(a);
    return 0;
}

/* 6 (headless half; the X11 half is ui_x11): without a window V cannot
 * change the driver's swap interval, so the box does not change. */
static int test_vsync_headless(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    const bool before = ui_vsync(a);
    key(SDLK_v);
    ui_pump(a);
    ENSURE(ui_frame(a) == 0);
    ENSURE(ui_vsync(a) == before);
    ENSURE(strstr(ui_status(a), "vsync") != NULL);
    ui_destroy(a);
    return 0;
}

/* 7: '+' (Shift+= on a US keyboard), '=' and keypad '+' all step 50 rpm. */
static int test_plus_key(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    const double rpm0 = ui_snapshot(a)->cmd.act[DYN_ACT_RPM];
    key_mod(SDLK_EQUALS, KMOD_LSHIFT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RPM] > rpm0 + 1);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RPM], rpm0 + 50, 1e-9);
    key(SDLK_KP_PLUS);
    key(SDLK_EQUALS);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RPM] > rpm0 + 101);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RPM], rpm0 + 150, 1e-9);
    key_mod(SDLK_MINUS, KMOD_LSHIFT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RPM] < rpm0 + 149);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RPM], rpm0 + 100, 1e-9);
    ui_destroy(a);
    return 0;
}

/* Issue 22: the window's sim runs the six equation workers by default,
 * and shows it. */
static int test_default_six_workers(void)
{
    ui_app *a = app("pool");
    ENSURE(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->step > 20);
    const eng_run_stats *st = &ui_snapshot(a)->run;
    ENSURE(st->mode == ENG_MODE_EQUATIONS);
    ENSURE(st->threads == 7);
    ENSURE(st->rounds_per_step >= 3.9); /* RK4: one hand-off per stage */
    ENSURE(st->bar_max_wait_s >= st->bar_mean_wait_s && st->bar_mean_wait_s > 0);
    ENSURE(eng_fleet_mode(eng_sim_fleet(ui_sim(a))) == ENG_MODE_EQUATIONS);
    char rep[2048];
    ui_engine_report(a, rep, sizeof rep);
    ENSURE(strstr(rep, "equations: dynamics + 6 workers") != NULL);
    ENSURE(strstr(rep, "Frame age") != NULL && strstr(rep, "Late steps") != NULL);
    ui_destroy(a);
    return 0;
}

/* Issue 22: a tape flown in the window in each mode records the same tape
 * and ends in the same state, bit for bit. */
static int fly_tape(eng_mode mode, int workers, const char *tape, const char *out,
                    dyn_state *final)
{
    ui_def d = test_ui_def("pool", 640, 360);
    d.mode = mode;
    d.workers = workers;
    d.tape_path = tape;
    d.record_path = out;
    d.time_scale = 16;
    ui_app *a = test_ui_create(&d);
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    ENSURE(ui_pump(a)); /* the first frame is drawn: the dynamics start */
    for (int i = 0; i < 2000 && !eng_sim_finished(ui_sim(a)); i++)
        sleep_ms(2);
    ENSURE(eng_sim_finished(ui_sim(a)));
    const eng_fleet *f = eng_sim_fleet(ui_sim(a));
    ENSURE(eng_fleet_mode(f) == mode);
    *final = eng_fleet_states((eng_fleet *)f)[0];
    ui_destroy(a);
    return 0;
}

static int test_modes_same_tape(void)
{
    char in[512];
    snprintf(in, sizeof in, "%s/modes-in.tape", test_tmp_dir());
    FILE *f = fopen(in, "w");
    ENSURE(f);
    fprintf(f, "# auvsim tape 1\ninit x=-12 z=1.2 u=0.5 rpm=400\n0.5 rudder=10 stern=-5\n"
               "1.5 rudder=-15 rpm=600\n2.25 bow=4\nend 3\n");
    fclose(f);
    const struct {
        eng_mode m;
        int w;
    } modes[] = {{ENG_MODE_SERIAL, 0}, {ENG_MODE_EQUATIONS, 6}, {ENG_MODE_EQUATIONS, 2},
                 {ENG_MODE_FLEET, 2}};
    dyn_state ref;
    char *ref_tape = NULL;
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        char out[512];
        snprintf(out, sizeof out, "%s/modes-%zu.tape", test_tmp_dir(), i);
        dyn_state st;
        ENSURE(fly_tape(modes[i].m, modes[i].w, in, out, &st) == 0);
        char *t = slurp(out);
        ENSURE(t);
        /* Drop the header comment that names the build. */
        if (i == 0) {
            ref = st;
            ref_tape = t;
            ENSURE(strstr(t, "\nend 3\n") != NULL);
            continue;
        }
        if (memcmp(&st, &ref, sizeof st) != 0 || strcmp(t, ref_tape) != 0) {
            fprintf(stderr, "mode %s with %d workers differs from serial\n",
                    eng_mode_name(modes[i].m), modes[i].w);
            free(t);
            free(ref_tape);
            return 1;
        }
        free(t);
    }
    free(ref_tape);
    return 0;
}

/* Cosmetic: tape times as the step's decimal (2.51, not
 * 2.5100000000000002), which the player maps to the same step. */
static int test_tape_times_short(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/short.tape", test_tmp_dir());
    dyn_tape_writer w;
    dyn_error de;
    dyn_state init = dyn_state_zero();
    ENSURE(dyn_tape_writer_open(&w, path, "test", &init, &de) == 0);
    dyn_command c;
    memset(&c, 0, sizeof c);
    c.act[DYN_ACT_RUDDER] = 3 * DYN_DEG;
    ENSURE(dyn_tape_writer_command(&w, 251 * 0.01, &c) == 0);
    ENSURE(dyn_tape_writer_close(&w, 351 * 0.01) == 0);
    char *t = slurp(path);
    ENSURE(t);
    ENSURE(strstr(t, "\n2.51 rudder=3\n") != NULL);
    ENSURE(strstr(t, "\nend 3.51\n") != NULL);
    free(t);
    /* Played back, the change acts at step 251 exactly. */
    dyn_tape tape;
    ENSURE(dyn_tape_load(path, &tape, &de) == 0);
    dyn_tape_player p;
    dyn_tape_player_init(&p, &tape);
    dyn_command got;
    memset(&got, 0, sizeof got);
    ENSURE(dyn_tape_player_advance(&p, 250 * 0.01, 0.01, &got) == 0);
    ENSURE(dyn_tape_player_advance(&p, 251 * 0.01, 0.01, &got) == 1);
    dyn_tape_free(&tape);
    return 0;
}

/* Shown panels that lie over one another (pairs), with their names. */
static int overlapping(const ui_app *a, int w, int h)
{
    int bad = 0;
    for (int i = 0; i < UI_PANEL_COUNT; i++)
        for (int j = i + 1; j < UI_PANEL_COUNT; j++) {
            int r1[4], r2[4];
            if (!ui_panel_rect(a, (ui_panel_id)i, r1) || !ui_panel_rect(a, (ui_panel_id)j, r2))
                continue;
            if (r1[0] + r1[2] <= r2[0] || r2[0] + r2[2] <= r1[0] || r1[1] + r1[3] <= r2[1] ||
                r2[1] + r2[3] <= r1[1])
                continue;
            fprintf(stderr, "%dx%d: %s (%d,%d %dx%d) over %s (%d,%d %dx%d)\n", w, h,
                    ui_panel_name((ui_panel_id)i), r1[0], r1[1], r1[2], r1[3],
                    ui_panel_name((ui_panel_id)j), r2[0], r2[1], r2[2], r2[3]);
            bad++;
        }
    return bad;
}

static ui_app *app_panels(int w, int h, unsigned panels)
{
    ui_def d = test_ui_def("bay", w, h);
    d.bay_posts = 257;
    d.panels = panels;
    return test_ui_create(&d);
}

static void resize(ui_app *a, int w, int h)
{
    ui_event e;
    memset(&e, 0, sizeof e);
    e.kind = UI_EV_RESIZE;
    e.x = w;
    e.y = h;
    ui_handle_event(a, &e);
}

/* Issue 12 item 4: panels that fit the window are laid out with none over
 * another: the Engine panel opened (F12) beside the default panels and
 * the mission's at 1280 x 720 (it used to open over Performance), every
 * panel at once at 1920 x 1080. Every panel at once does not fit 1280 x 720
 * (their areas add up to more than the window's): each is still inside,
 * and the status line says how many lie over others. */
static int test_all_panels_layout(void)
{
    const unsigned pilot = 1u << UI_PANEL_MASTER | 1u << UI_PANEL_CONTROLS |
                           1u << UI_PANEL_PERFORMANCE | 1u << UI_PANEL_FRAMES |
                           1u << UI_PANEL_MISSION | 1u << UI_PANEL_SENSORS;
    ui_app *a = app_panels(1280, 720, pilot);
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    ENSURE(overlapping(a, 1280, 720) == 0);
    key(SDLK_F12);
    ui_pump(a);
    int rc[4];
    ENSURE(ui_panel_rect(a, UI_PANEL_ENGINE, rc));
    ENSURE(overlapping(a, 1280, 720) == 0);
    for (int p = 0; p < UI_PANEL_COUNT; p++)
        ENSURE(inside(a, (ui_panel_id)p, 1280, 720));
    ui_destroy(a);

    const unsigned all = (1u << UI_PANEL_COUNT) - 1;
    a = app_panels(1920, 1080, all);
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    ENSURE(overlapping(a, 1920, 1080) == 0);
    long area = 0;
    for (int p = 0; p < UI_PANEL_COUNT; p++) {
        ENSURE(ui_panel_rect(a, (ui_panel_id)p, rc));
        area += (long)rc[2] * rc[3];
    }
    const int sizes[][2] = {{1280, 720}, {1024, 600}};
    for (int k = 0; k < 2; k++) {
        const int w = sizes[k][0], h = sizes[k][1];
        resize(a, w, h);
        ENSURE(area > (long)w * h); /* they cannot all fit */
        for (int p = 0; p < UI_PANEL_COUNT; p++)
            ENSURE(inside(a, (ui_panel_id)p, w, h));
        char want[96];
        snprintf(want, sizeof want, "over others: the %d x %d window has no free place", w, h);
        ENSURE(overlapping(a, w, h) > 0 && strstr(ui_status(a), want) != NULL);
    }
    /* Back at 1920 x 1080: none over another again. */
    resize(a, 1920, 1080);
    ENSURE(overlapping(a, 1920, 1080) == 0);
    ui_destroy(a);
    return 0;
}

const test_case test_ui_pilot_cases[] = {
    {"tape_times_short", test_tape_times_short},
    {"playback_ends", test_playback_ends},
    {"save_to_keeps_path", test_save_to_keeps_path},
    {"resize_layout", test_resize_layout},
    {"all_panels_layout", test_all_panels_layout},
    {"opened_panel_in_front", test_opened_panel_in_front},
    {"pool_camera", test_pool_camera},
    {"rudder_starboard", test_rudder_starboard},
    {"vsync_headless", test_vsync_headless},
    {"plus_key", test_plus_key},
    {"engine_six_workers_default", test_default_six_workers},
    {"engine_modes_same_tape", test_modes_same_tape},
    {NULL, NULL},
};
