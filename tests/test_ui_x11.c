/* SPDX-License-Identifier: MIT
 * ui/ in a real X11 window (ctest runs these under xvfb-run, which has no
 * window manager, as issue 19 found it): F11 follows the size the window
 * really has, and the Vsync box shows the swap interval the driver has. */
#include "harness.h"
#include "harness_ui.h"
#include "ui.h"

#include <SDL.h>
#include <stdlib.h>
#include <string.h>

static ui_app *window_app(void)
{
    const char *d = getenv("DISPLAY");
    if (!d || !*d) {
        fprintf(stderr, "ui_x11: no DISPLAY (ctest runs this module under xvfb-run)\n");
        return NULL;
    }
    ui_def def = test_ui_def("pool", 800, 500);
    def.window = true; /* a real X11 window, this module's point */
    return test_ui_create(&def);
}

static void key(SDL_Keycode k) { test_key(k, KMOD_NONE); }

/* 10: F11 without a window manager: the window stays 800 x 500 and so do
 * the layout and the renderer; F11 again changes nothing either. */
static int test_fullscreen_follows_window(void)
{
    ui_app *a = window_app();
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    for (int round = 0; round < 2; round++) {
        key(SDLK_F11);
        for (int i = 0; i < 10; i++) {
            ui_pump(a);
            ENSURE(ui_frame(a) == 0);
        }
        int w, h, rw, rh;
        ui_size(a, &w, &h);
        ren_size(ui_ren(a), &rw, &rh);
        ENSURE(w == 800 && h == 500);
        ENSURE(rw == 800 && rh == 500);
        ENSURE(strstr(ui_status(a), "full screen refused") != NULL);
    }
    ui_destroy(a);
    return 0;
}

/* 6: V, then the box shows what the driver has (Xvfb refuses interval 0). */
static int test_vsync_box_is_driver(void)
{
    ui_app *a = window_app();
    ENSURE(a);
    ENSURE(ui_frame(a) == 0);
    for (int round = 0; round < 2; round++) {
        key(SDLK_v);
        ui_pump(a);
        ENSURE(ui_frame(a) == 0);
        const int interval = SDL_GL_GetSwapInterval(); /* this thread has the context */
        fprintf(stderr, "round %d: box %d, interval %d, status %s\n", round, ui_vsync(a), interval,
                ui_status(a));
        ENSURE(ui_vsync(a) == (interval != 0));
    }
    ui_destroy(a);
    return 0;
}

const test_case test_ui_x11_cases[] = {
    {"fullscreen_follows_window", test_fullscreen_follows_window},
    {"vsync_box_is_driver", test_vsync_box_is_driver},
    {NULL, NULL},
};
