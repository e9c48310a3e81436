/* SPDX-License-Identifier: MIT
 * The window tests' shared set-up of harness_ui.h. */
#include "harness_ui.h"

#include <stdio.h>
#include <string.h>

ui_def test_ui_def(const char *world, int width, int height)
{
    ui_def d = ui_default_def();
    d.world = world;
    d.width = width;
    d.height = height;
    d.window = false;   /* headless target, SDL events only */
    d.threaded = false; /* ui_frame on this thread */
    return d;
}

ui_app *test_ui_create(const ui_def *d)
{
    char err[512];
    ui_app *a = ui_create(d, err, sizeof err);
    if (!a)
        fprintf(stderr, "ui_create: %s\n", err);
    return a;
}

void test_key(SDL_Keycode k, Uint16 mod)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = SDL_KEYDOWN;
    e.key.keysym.sym = k;
    e.key.keysym.mod = mod;
    e.key.state = SDL_PRESSED;
    SDL_PushEvent(&e);
}
