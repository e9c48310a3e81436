/* SPDX-License-Identifier: MIT
 * The platform contract: everything ui/ needs from SDL2, implemented by
 * ui_platform_sdl.c alone (the only ui/ file that includes SDL).
 *
 *   ui_platform_create   main thread: SDL_Init; with `window` an SDL window
 *                        with an OpenGL 3.3 core context (created, then
 *                        released so that the render thread can take it);
 *                        without, the event subsystem only. Opens the first
 *                        game controller, if any.
 *   ui_platform_poll     main thread: the next event, translated.
 *   ui_platform_make_current / ui_platform_swap / ui_platform_release:
 *                        the thread that draws.
 *   ui_platform_set_*    main thread.
 */
#ifndef AUVSIM_UI_PLATFORM_H
#define AUVSIM_UI_PLATFORM_H

#include "ui.h"

typedef struct ui_platform ui_platform;

ui_platform *ui_platform_create(int width, int height, bool window, bool fullscreen,
                                char *err, size_t err_size);
void ui_platform_destroy(ui_platform *p);
bool ui_platform_poll(ui_platform *p, ui_event *e);
bool ui_platform_has_window(const ui_platform *p);
int ui_platform_make_current(ui_platform *p);
void ui_platform_release(ui_platform *p);
void ui_platform_swap(ui_platform *p);
/* Ask for a swap interval; false when the driver refused (Xvfb refuses
 * swap interval 0). The thread whose context is current. */
bool ui_platform_set_vsync(ui_platform *p, bool on);
/* Whether the driver waits for the display now (what it reports, which is
 * what the Vsync box shows). */
bool ui_platform_vsync_on(ui_platform *p);
/* Ask for full screen (or back) and report the size the window has after
 * the request (*w, *h, pixels). false when the window did not change
 * (no window manager to grant it): then SDL is put back to windowed. */
bool ui_platform_set_fullscreen(ui_platform *p, bool on, int *w, int *h);
/* The size the window's drawable really has (on X11 asked of the server:
 * SDL's own figure follows requests that nobody granted). */
void ui_platform_drawable_size(ui_platform *p, int *w, int *h);
/* Drawable pixels per window point (high-DPI displays), 1 elsewhere. */
double ui_platform_pixel_ratio(ui_platform *p);
const char *ui_platform_driver(const ui_platform *p);
void ui_platform_text_input(ui_platform *p, bool on);

#endif
