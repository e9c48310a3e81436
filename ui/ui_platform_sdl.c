/* SPDX-License-Identifier: MIT
 * SDL2 behind ui_platform.h: the window, its GL 3.3 core context, events,
 * and the game controller as the thesis's spaceball. */
#include "ui_platform.h"

#include <SDL.h>
#include <SDL_syswm.h>
#include <X11/Xlib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct ui_platform {
    SDL_Window *win;
    SDL_GLContext gl;
    SDL_GameController *pad;
    bool fullscreen;
};

ui_platform *ui_platform_create(int width, int height, bool window, bool fullscreen,
                                char *err, size_t err_size)
{
    Uint32 sub = SDL_INIT_EVENTS | SDL_INIT_GAMECONTROLLER | SDL_INIT_JOYSTICK;
    if (window)
        sub |= SDL_INIT_VIDEO;
    SDL_SetHint(SDL_HINT_VIDEO_HIGHDPI_DISABLED, "0");
    if (SDL_Init(sub) != 0) {
        /* Controllers are optional: retry without them. */
        sub &= ~(Uint32)(SDL_INIT_GAMECONTROLLER | SDL_INIT_JOYSTICK);
        if (SDL_Init(sub) != 0) {
            snprintf(err, err_size, "SDL_Init: %s", SDL_GetError());
            return NULL;
        }
    }
    ui_platform *p = calloc(1, sizeof *p);
    if (!p) {
        snprintf(err, err_size, "out of memory");
        SDL_Quit();
        return NULL;
    }
    if (window) {
        SDL_GL_SetAttribute(SDL_GL_CONTEXT_MAJOR_VERSION, 3);
        SDL_GL_SetAttribute(SDL_GL_CONTEXT_MINOR_VERSION, 3);
        SDL_GL_SetAttribute(SDL_GL_CONTEXT_PROFILE_MASK, SDL_GL_CONTEXT_PROFILE_CORE);
        SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
        SDL_GL_SetAttribute(SDL_GL_DEPTH_SIZE, 24);
        Uint32 flags = SDL_WINDOW_OPENGL | SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI;
        if (fullscreen)
            flags |= SDL_WINDOW_FULLSCREEN_DESKTOP;
        p->win = SDL_CreateWindow("auvsim pilot: NPS AUV II", SDL_WINDOWPOS_CENTERED,
                                  SDL_WINDOWPOS_CENTERED, width, height, flags);
        if (!p->win) {
            snprintf(err, err_size, "SDL_CreateWindow: %s", SDL_GetError());
            ui_platform_destroy(p);
            return NULL;
        }
        p->gl = SDL_GL_CreateContext(p->win);
        if (!p->gl) {
            snprintf(err, err_size, "no OpenGL 3.3 core context: %s", SDL_GetError());
            ui_platform_destroy(p);
            return NULL;
        }
        p->fullscreen = fullscreen;
        /* Hand the context to whichever thread draws. */
        SDL_GL_MakeCurrent(p->win, NULL);
    }
    if (SDL_WasInit(SDL_INIT_GAMECONTROLLER))
        for (int i = 0; i < SDL_NumJoysticks() && !p->pad; i++)
            if (SDL_IsGameController(i))
                p->pad = SDL_GameControllerOpen(i);
    return p;
}

void ui_platform_destroy(ui_platform *p)
{
    if (!p)
        return;
    if (p->pad)
        SDL_GameControllerClose(p->pad);
    if (p->gl)
        SDL_GL_DeleteContext(p->gl);
    if (p->win)
        SDL_DestroyWindow(p->win);
    free(p);
    SDL_Quit();
}

bool ui_platform_has_window(const ui_platform *p) { return p->win != NULL; }

int ui_platform_make_current(ui_platform *p)
{
    return p->win ? SDL_GL_MakeCurrent(p->win, p->gl) : -1;
}

void ui_platform_release(ui_platform *p)
{
    if (p->win)
        SDL_GL_MakeCurrent(p->win, NULL);
}

void ui_platform_swap(ui_platform *p)
{
    if (p->win)
        SDL_GL_SwapWindow(p->win);
}

bool ui_platform_set_vsync(ui_platform *p, bool on)
{
    return p->win && SDL_GL_SetSwapInterval(on ? 1 : 0) == 0;
}

bool ui_platform_vsync_on(ui_platform *p) { return p->win && SDL_GL_GetSwapInterval() != 0; }

/* The X server's idea of the window's size; false when not on X11. */
static bool x11_size(ui_platform *p, int *w, int *h)
{
    SDL_SysWMinfo info;
    SDL_VERSION(&info.version);
    if (!SDL_GetWindowWMInfo(p->win, &info) || info.subsystem != SDL_SYSWM_X11)
        return false;
    XWindowAttributes at;
    XSync(info.info.x11.display, False);
    if (!XGetWindowAttributes(info.info.x11.display, info.info.x11.window, &at))
        return false;
    *w = at.width;
    *h = at.height;
    return true;
}

void ui_platform_drawable_size(ui_platform *p, int *w, int *h)
{
    if (!p->win)
        return;
    if (!x11_size(p, w, h))
        SDL_GL_GetDrawableSize(p->win, w, h);
}

double ui_platform_pixel_ratio(ui_platform *p)
{
    if (!p->win)
        return 1.0;
    int ww, wh, dw, dh;
    SDL_GetWindowSize(p->win, &ww, &wh);
    SDL_GL_GetDrawableSize(p->win, &dw, &dh);
    return ww > 0 && dw > ww ? (double)dw / ww : 1.0;
}

bool ui_platform_set_fullscreen(ui_platform *p, bool on, int *w, int *h)
{
    if (!p->win)
        return false;
    int w0 = 0, h0 = 0;
    ui_platform_drawable_size(p, &w0, &h0);
    if (SDL_SetWindowFullscreen(p->win, on ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0) != 0) {
        *w = w0, *h = h0;
        return false;
    }
    /* A window manager grants it within a few frames; without one nothing
     * happens (and SDL believes it did). */
    int w1 = w0, h1 = h0;
    for (int i = 0; i < 25 && w1 == w0 && h1 == h0; i++) {
        SDL_Delay(10);
        SDL_PumpEvents();
        ui_platform_drawable_size(p, &w1, &h1);
    }
    *w = w1, *h = h1;
    if (w1 == w0 && h1 == h0) {
        /* Put SDL back in step with the window as it is. */
        SDL_SetWindowFullscreen(p->win, p->fullscreen ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0);
        SDL_SetWindowSize(p->win, w0, h0);
        return false;
    }
    p->fullscreen = on;
    return true;
}

const char *ui_platform_driver(const ui_platform *p)
{
    (void)p;
    const char *d = SDL_GetCurrentVideoDriver();
    return d ? d : "none";
}

void ui_platform_text_input(ui_platform *p, bool on)
{
    (void)p;
    if (on)
        SDL_StartTextInput();
    else
        SDL_StopTextInput();
}

static int map_key(SDL_Keycode k)
{
    if (k >= 32 && k < 127)
        return (k >= 'A' && k <= 'Z') ? k - 'A' + 'a' : (int)k;
    switch (k) {
    case SDLK_ESCAPE: return UI_KEY_ESCAPE;
    case SDLK_RETURN:
    case SDLK_KP_ENTER: return UI_KEY_RETURN;
    case SDLK_BACKSPACE: return UI_KEY_BACKSPACE;
    case SDLK_TAB: return UI_KEY_TAB;
    case SDLK_LEFT: return UI_KEY_LEFT;
    case SDLK_RIGHT: return UI_KEY_RIGHT;
    case SDLK_UP: return UI_KEY_UP;
    case SDLK_DOWN: return UI_KEY_DOWN;
    case SDLK_PAGEUP: return UI_KEY_PAGEUP;
    case SDLK_PAGEDOWN: return UI_KEY_PAGEDOWN;
    case SDLK_HOME: return UI_KEY_HOME;
    case SDLK_END: return UI_KEY_END;
    case SDLK_KP_PLUS: return '+';
    case SDLK_KP_MINUS: return '-';
    default:
        if (k >= SDLK_F1 && k <= SDLK_F12)
            return UI_KEY_F1 + (int)(k - SDLK_F1);
        return 0;
    }
}

/* High-DPI: SDL reports the mouse in window points, we draw in pixels. */
static void to_pixels(const ui_platform *p, int *x, int *y)
{
    if (!p->win)
        return;
    int ww, wh, dw, dh;
    SDL_GetWindowSize(p->win, &ww, &wh);
    SDL_GL_GetDrawableSize(p->win, &dw, &dh);
    if (ww > 0 && wh > 0 && (dw != ww || dh != wh)) {
        *x = *x * dw / ww;
        *y = *y * dh / wh;
    }
}

bool ui_platform_poll(ui_platform *p, ui_event *e)
{
    SDL_Event ev;
    while (SDL_PollEvent(&ev)) {
        memset(e, 0, sizeof *e);
        switch (ev.type) {
        case SDL_QUIT:
            e->kind = UI_EV_QUIT;
            return true;
        case SDL_KEYDOWN: {
            e->kind = UI_EV_KEY;
            e->key = map_key(ev.key.keysym.sym);
            SDL_Keymod m = ev.key.keysym.mod;
            e->mods = ((m & KMOD_SHIFT) ? UI_MOD_SHIFT : 0) | ((m & KMOD_CTRL) ? UI_MOD_CTRL : 0) |
                      ((m & KMOD_ALT) ? UI_MOD_ALT : 0);
            if (e->key == 0)
                continue;
            return true;
        }
        case SDL_TEXTINPUT:
            e->kind = UI_EV_TEXT;
            snprintf(e->text, sizeof e->text, "%s", ev.text.text);
            return true;
        case SDL_MOUSEBUTTONDOWN:
        case SDL_MOUSEBUTTONUP:
            e->kind = ev.type == SDL_MOUSEBUTTONDOWN ? UI_EV_MOUSE_DOWN : UI_EV_MOUSE_UP;
            e->x = ev.button.x;
            e->y = ev.button.y;
            e->button = ev.button.button == SDL_BUTTON_LEFT    ? 1
                        : ev.button.button == SDL_BUTTON_RIGHT ? 3
                                                               : 2;
            to_pixels(p, &e->x, &e->y);
            return true;
        case SDL_MOUSEMOTION:
            e->kind = UI_EV_MOUSE_MOVE;
            e->x = ev.motion.x;
            e->y = ev.motion.y;
            e->dx = ev.motion.xrel;
            e->dy = ev.motion.yrel;
            e->button = ((ev.motion.state & SDL_BUTTON_LMASK) ? 1 : 0) |
                        ((ev.motion.state & SDL_BUTTON_RMASK) ? 4 : 0);
            to_pixels(p, &e->x, &e->y);
            return true;
        case SDL_MOUSEWHEEL: {
            e->kind = UI_EV_WHEEL;
            int mx = 0, my = 0;
            SDL_GetMouseState(&mx, &my);
            e->x = mx;
            e->y = my;
            to_pixels(p, &e->x, &e->y);
            e->value = (float)ev.wheel.y;
            return true;
        }
        case SDL_WINDOWEVENT:
            if (ev.window.event == SDL_WINDOWEVENT_SIZE_CHANGED) {
                e->kind = UI_EV_RESIZE;
                ui_platform_drawable_size(p, &e->x, &e->y);
                return true;
            }
            continue;
        case SDL_CONTROLLERDEVICEADDED:
            if (!p->pad)
                p->pad = SDL_GameControllerOpen(ev.cdevice.which);
            continue;
        case SDL_CONTROLLERAXISMOTION:
            /* The spaceball's six axes: left x rudder, left y stern planes,
             * right y bow planes, right x unused, triggers rpm down / up. */
            e->kind = UI_EV_AXIS;
            e->key = ev.caxis.axis;
            e->value = (float)ev.caxis.value / 32767.0f;
            return true;
        case SDL_CONTROLLERBUTTONDOWN:
            e->kind = UI_EV_BUTTON;
            e->key = ev.cbutton.button;
            return true;
        default:
            continue;
        }
    }
    return false;
}
