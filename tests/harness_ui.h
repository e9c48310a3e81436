/* SPDX-License-Identifier: MIT
 * The window tests' shared set-up, written once: a headless window's
 * definition, its creation with the reason on stderr when it fails, and a
 * synthetic key press. */
#ifndef AUVSIM_TEST_HARNESS_UI_H
#define AUVSIM_TEST_HARNESS_UI_H

#include "ui.h"

#include <SDL.h>

/* ui_default_def() in world, width x height, headless (no window: SDL
 * events only) and drawn by ui_frame on the calling thread. */
ui_def test_ui_def(const char *world, int width, int height);

/* ui_create(d), printing "ui_create: why" on stderr when it fails (NULL). */
ui_app *test_ui_create(const ui_def *d);

/* A key press with modifiers mod (KMOD_NONE for none) into SDL's queue. */
void test_key(SDL_Keycode k, Uint16 mod);

#endif
