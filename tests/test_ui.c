/* SPDX-License-Identifier: MIT
 * ui/: the piloting window driven by synthetic SDL events (pushed into
 * SDL's queue, read back by the platform file like a user's), drawing
 * headless (EGL surfaceless); the commands, files and state that result. */
#include "harness.h"
#include "harness_ui.h"
#include "ui.h"

#include <SDL.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static ui_app *make_app(const char *world)
{
    ui_def d = test_ui_def(world, 1280, 720); /* the default layout's size: panels side by side */
    d.bay_posts = 257;
    return test_ui_create(&d);
}

static void push_key(SDL_Keycode k) { test_key(k, KMOD_NONE); }

/* Typed text, in SDL's 31-byte pieces. */
static void push_text(const char *t)
{
    size_t n = strlen(t);
    for (size_t i = 0; i < n; i += 31) {
        SDL_Event e;
        memset(&e, 0, sizeof e);
        e.type = SDL_TEXTINPUT;
        size_t k = n - i < 31 ? n - i : 31;
        memcpy(e.text.text, t + i, k);
        e.text.text[k] = '\0';
        SDL_PushEvent(&e);
    }
}

static void push_click(int x, int y)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = SDL_MOUSEBUTTONDOWN;
    e.button.button = SDL_BUTTON_LEFT;
    e.button.x = x;
    e.button.y = y;
    SDL_PushEvent(&e);
    e.type = SDL_MOUSEBUTTONUP;
    SDL_PushEvent(&e);
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Frames until pred holds (or ~3 s). */
#define FRAMES_UNTIL(a, pred)                                    \
    do {                                                         \
        for (int tries_ = 0; tries_ < 300 && !(pred); tries_++) { \
            ui_pump(a);                                          \
            ui_frame(a);                                         \
            sleep_ms(10);                                        \
        }                                                        \
    } while (0)

/* Click the rudder slider right of centre, then press Left: the commands
 * reach the sim's queue and the snapshot shows them. */
static int test_rudder_control(void)
{
    ui_app *a = make_app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    int row = ui_row_find(a, UI_PANEL_CONTROLS, "rudder");
    ENSURE(row >= 0);
    int rc[4];
    ENSURE(ui_row_rect(a, UI_PANEL_CONTROLS, row, rc));
    const double lim = ui_vehicle(a)->act_max[DYN_ACT_RUDDER];
    /* Click at 25 % of the slider's bar: left of centre is to port, a
     * positive rudder. */
    int bar[4];
    ENSURE(ui_slider_rect(a, UI_PANEL_CONTROLS, row, bar));
    unsigned long sent = ui_commands_sent(a);
    push_click(bar[0] + bar[2] / 4, rc[1] + rc[3] / 2);
    ENSURE(ui_pump(a));
    ENSURE(ui_commands_sent(a) == sent + 1);
    const double want = 0.5 * lim;
    FRAMES_UNTIL(a, fabs(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] - want) < 0.02 * lim);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER], want, 0.02 * lim);
    /* Left arrow: 2 degrees more to port. */
    double before = ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER];
    push_key(SDLK_LEFT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] > before + 1.9 * DYN_DEG);
    ENSURE_NEAR(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER], before + 2 * DYN_DEG, 1e-9);
    /* And the fin follows the command (first-order lag). */
    FRAMES_UNTIL(a, ui_snapshot(a)->state.act[DYN_ACT_RUDDER] > 0.5 * before);
    ENSURE(ui_snapshot(a)->state.act[DYN_ACT_RUDDER] > 0.5 * before);
    /* Quit with Escape. */
    push_key(SDLK_ESCAPE);
    ENSURE(!ui_pump(a));
    ui_destroy(a);
    return 0;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Type the tape's path into the recorder, press R, move the rudder, press
 * X: the tape holds the initial state and the change; P plays it back. */
static int test_record_tape(void)
{
    ui_app *a = make_app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    push_key(SDLK_F5); /* show the recorder */
    ui_pump(a);
    int row = ui_row_find(a, UI_PANEL_RECORDER, "recfile");
    ENSURE(row >= 0);
    int rc[4];
    ENSURE(ui_row_rect(a, UI_PANEL_RECORDER, row, rc));
    char path[512];
    snprintf(path, sizeof path, "%s/pilot.tape", test_tmp_dir());
    push_click(rc[0] + rc[2] / 2, rc[1] + rc[3] / 2);
    for (int i = 0; i < 40; i++)
        push_key(SDLK_BACKSPACE);
    push_text(path);
    push_key(SDLK_RETURN);
    ui_pump(a);
    push_key(SDLK_r);
    ui_pump(a);
    ENSURE(ui_recording(a) && strcmp(ui_recording(a), path) == 0);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.2);
    push_key(SDLK_LEFT);
    ui_pump(a);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] > 1.9 * DYN_DEG);
    FRAMES_UNTIL(a, ui_snapshot(a)->t > 0.6);
    push_key(SDLK_x);
    ui_pump(a);
    ENSURE(ui_recording(a) == NULL);
    const char *tape = slurp(path);
    ENSURE(tape);
    ENSURE(strstr(tape, "# auvsim tape 1") != NULL);
    ENSURE(strstr(tape, "\ninit ") != NULL);
    ENSURE(strstr(tape, "rudder=2") != NULL);
    ENSURE(strstr(tape, "\nend ") != NULL);
    dyn_tape t;
    dyn_error de;
    ENSURE(dyn_tape_load(path, &t, &de) == 0);
    ENSURE(t.event_count >= 1);
    dyn_tape_free(&t);
    /* Play it: the tape's file is the recorded one; the sim restarts from
     * its init line. */
    push_key(SDLK_p);
    ui_pump(a);
    ENSURE(strstr(ui_status(a), "playing") != NULL);
    FRAMES_UNTIL(a, ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] > 1.9 * DYN_DEG);
    ENSURE(ui_snapshot(a)->cmd.act[DYN_ACT_RUDDER] > 1.9 * DYN_DEG);
    ui_destroy(a);
    return 0;
}

/* Edit Xudot in the coefficients panel: ENG_CMD_SET_PARAM reaches the sim
 * (its message comes back) and the mass matrix changes. */
static int test_coefficient_edit(void)
{
    ui_app *a = make_app("pool");
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    push_key(SDLK_F9); /* show the coefficients */
    ui_pump(a);
    int row = ui_row_find(a, UI_PANEL_COEFFICIENTS, "Xudot");
    ENSURE(row >= 0);
    int rc[4];
    ENSURE(ui_row_rect(a, UI_PANEL_COEFFICIENTS, row, rc));
    const double m00 = ui_vehicle(a)->mass_matrix[0][0];
    const double xudot = ui_vehicle(a)->p[DYN_P_Xudot];
    push_click(rc[0] + rc[2] - 20, rc[1] + rc[3] / 2);
    for (int i = 0; i < 30; i++)
        push_key(SDLK_BACKSPACE);
    push_text("-0.02");
    push_key(SDLK_RETURN);
    ui_pump(a);
    ENSURE_NEAR(ui_vehicle(a)->p[DYN_P_Xudot], -0.02, 1e-15);
    ENSURE(xudot != -0.02);
    ENSURE(ui_vehicle(a)->mass_matrix[0][0] > m00); /* -Xudot adds mass */
    FRAMES_UNTIL(a, strstr(ui_status(a), "mass matrix re-inverted") != NULL);
    ENSURE(strstr(ui_status(a), "Xudot") != NULL);
    ENSURE(strstr(ui_status(a), "mass matrix re-inverted") != NULL);
    /* An unphysical value is refused and nothing is sent. */
    unsigned long sent = ui_commands_sent(a);
    push_click(rc[0] + rc[2] - 20, rc[1] + rc[3] / 2);
    for (int i = 0; i < 30; i++)
        push_key(SDLK_BACKSPACE);
    push_text("abc");
    push_key(SDLK_RETURN);
    ui_pump(a);
    ENSURE(ui_commands_sent(a) == sent);
    ENSURE(strstr(ui_status(a), "not a number") != NULL);
    /* Save the edited vehicle and read it back. */
    char path[512];
    snprintf(path, sizeof path, "%s/edited.h", test_tmp_dir());
    int srow = ui_row_find(a, UI_PANEL_COEFFICIENTS, "save");
    ENSURE(srow >= 0 && ui_row_rect(a, UI_PANEL_COEFFICIENTS, srow, rc));
    push_click(rc[0] + rc[2] / 2, rc[1] + rc[3] / 2);
    for (int i = 0; i < 40; i++)
        push_key(SDLK_BACKSPACE);
    push_text(path);
    push_key(SDLK_RETURN);
    ui_pump(a);
    dyn_vehicle v;
    dyn_error de;
    ENSURE(dyn_vehicle_load(path, &v, NULL, &de) == 0);
    ENSURE_NEAR(v.p[DYN_P_Xudot], -0.02, 1e-15);
    ui_destroy(a);
    return 0;
}

/* The bay, every panel, the help overlay: a frame with pixels and a PNG;
 * then the same through the engine's render thread. */
static int test_frame_and_thread(void)
{
    ui_def d = ui_default_def();
    d.world = "bay";
    d.bay_posts = 257;
    d.width = 640;
    d.height = 360;
    d.window = false;
    d.threaded = false;
    d.panels = (1u << UI_PANEL_COUNT) - 1;
    d.help = true;
    char err[512];
    ui_app *a = ui_create(&d, err, sizeof err);
    ENSURE(a);
    for (int i = 0; i < 3; i++)
        ENSURE(ui_frame(a) == 0);
    ren_stats st = ren_get_stats(ui_ren(a));
    ENSURE(st.terrain_tris > 0);
    ENSURE(st.nonfinite_verts == 0);
    char path[512];
    snprintf(path, sizeof path, "%s/ui.png", test_tmp_dir());
    ENSURE(ui_screenshot(a, path, err, sizeof err) == 0);
    ENSURE(access(path, R_OK) == 0);
    /* Views cycle through the keys. */
    for (SDL_Keycode k = SDLK_1; k <= SDLK_4; k++) {
        push_key(k);
        ui_pump(a);
        ENSURE(ui_frame(a) == 0);
    }
    ui_destroy(a);
    d.threaded = true;
    d.panels = 0;
    d.help = false;
    a = ui_create(&d, err, sizeof err);
    ENSURE(a);
    double median = 0;
    snprintf(path, sizeof path, "%s/thread.png", test_tmp_dir());
    ENSURE(ui_run(a, 8, path, &median) == 0);
    ENSURE(median > 0);
    ENSURE(access(path, R_OK) == 0);
    ENSURE(strstr(ui_renderer_info(a), "OpenGL") != NULL);
    ui_destroy(a);
    return 0;
}

const test_case test_ui_cases[] = {
    {"rudder_control", test_rudder_control},
    {"record_tape", test_record_tape},
    {"coefficient_edit", test_coefficient_edit},
    {"frame_and_thread", test_frame_and_thread},
    {NULL, NULL},
};
