/* SPDX-License-Identifier: MIT
 * ui.h: auvsim's piloting window, the contract (issue 6; thesis ch. VII).
 *
 * What it is: the SDL2 window and its event loop, the thesis's panels
 * (master selection, controls, performance, frames, recorder, velocities,
 * bottom contour, terrain, coefficients, forces) drawn through render/'s
 * 2-D batch (never gl*), the views, keyboard / mouse / game-controller
 * input, a help overlay, and the recorder buttons. It wires an eng_sim (the
 * dynamics thread) and an eng_terrain (the VTRA builder) to the renderer.
 *
 * Threads (the clean split the design card asks for: engine/ starts every
 * thread, ui/ only supplies the work):
 *   - main thread: ui_create, ui_pump (SDL events -> panels -> commands
 *     into the sim's SPSC queue; the main thread is its single producer),
 *     ui_run, ui_destroy;
 *   - render thread: started by ui_run through eng_render_create (engine/
 *     eng_render_thread.c) when ui_def.threaded; it owns the GL context and
 *     calls ui_frame, which draws the newest snapshot (one frame behind),
 *     hands the camera to the terrain thread and takes its newest mesh.
 *   The two share the panel state under one mutex, held by the main thread
 *   while it handles an event and by the render thread while it draws the
 *   panels; the 3-D scene is drawn from a copy, outside the lock.
 *   Without `threaded` (tests), ui_frame runs on the calling thread.
 *
 * SDL lives in one file, ui/ui_platform_sdl.c, behind ui_platform.h; the
 * rest of ui/ sees only ui_event.
 */
#ifndef AUVSIM_UI_H
#define AUVSIM_UI_H

#include "eng.h"
#include "gnc.h"
#include "net.h"
#include "ren.h"

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Panels (thesis VII.B-I). */
typedef enum ui_panel_id {
    UI_PANEL_MASTER,
    UI_PANEL_CONTROLS,
    UI_PANEL_PERFORMANCE,
    UI_PANEL_FRAMES,
    UI_PANEL_RECORDER,
    UI_PANEL_VELOCITIES,
    UI_PANEL_CONTOUR,
    UI_PANEL_TERRAIN,
    UI_PANEL_COEFFICIENTS,
    UI_PANEL_FORCES,
    UI_PANEL_DIS, /* the DIS exercise: the link and the other entities */
    UI_PANEL_ENGINE,   /* the threads as they run (issue 22) */
    UI_PANEL_MISSION,  /* the mission the autopilot flies (issue 11) */
    UI_PANEL_SENSORS,  /* the mission's sensors as the pilot reads them (issue 12) */
    UI_PANEL_COUNT
} ui_panel_id;

const char *ui_panel_name(ui_panel_id p); /* "master", "controls", ... */
ui_panel_id ui_panel_find(const char *name); /* UI_PANEL_COUNT if unknown */

/* Keys: printable ASCII as itself (letters lower case), the rest here. */
enum {
    UI_KEY_ESCAPE = 27,
    UI_KEY_RETURN = 13,
    UI_KEY_BACKSPACE = 8,
    UI_KEY_TAB = 9,
    UI_KEY_LEFT = 256,
    UI_KEY_RIGHT,
    UI_KEY_UP,
    UI_KEY_DOWN,
    UI_KEY_PAGEUP,
    UI_KEY_PAGEDOWN,
    UI_KEY_HOME,
    UI_KEY_END,
    UI_KEY_F1, /* F1 .. F12 consecutive */
    UI_KEY_F12 = UI_KEY_F1 + 11,
};
enum { UI_MOD_SHIFT = 1, UI_MOD_CTRL = 2, UI_MOD_ALT = 4 };

typedef enum ui_event_kind {
    UI_EV_NONE,
    UI_EV_QUIT,
    UI_EV_KEY,        /* key, mods */
    UI_EV_TEXT,       /* text: typed characters (UTF-8) */
    UI_EV_MOUSE_DOWN, /* x, y, button 1 left 2 middle 3 right */
    UI_EV_MOUSE_UP,
    UI_EV_MOUSE_MOVE, /* x, y, dx, dy, buttons held (bit 0 left, 2 right) */
    UI_EV_WHEEL,      /* x, y (pointer), value: notches, + away from the user */
    UI_EV_RESIZE,     /* x, y: new size in pixels */
    UI_EV_AXIS,       /* controller axis 0..5 (see ui_pump), value -1..1 */
    UI_EV_BUTTON,     /* controller button, key = index */
} ui_event_kind;

typedef struct ui_event {
    ui_event_kind kind;
    int key, mods;
    int x, y, dx, dy, button;
    float value;
    char text[32];
} ui_event;

#define UI_DEF_COOKIE 0x55494446

typedef struct ui_def {
    int cookie;                /* from ui_default_def */
    const char *vehicle_path;  /* NULL: the built-in NPS AUV II */
    const char *world;         /* "bay" (default), "pool", "flat", "terrain:FILE" */
    int bay_posts;             /* 0: the full 4097-post bay; tests use 513 */
    const char *tape_path;     /* replay this tape from the start (or NULL) */
    const char *record_path;   /* record from the start to this tape (or NULL) */
    int width, height;         /* window / target pixels */
    ren_view view;
    bool window;               /* an SDL window (false: headless EGL, events only) */
    bool threaded;             /* draw on the engine's render thread */
    bool vsync;
    bool fullscreen;
    bool help;                 /* start with the help overlay */
    bool grid;                 /* start with the terrain's wireframe grid */
    unsigned panels;           /* visible panels: bit per ui_panel_id */
    double time_scale;         /* 1 = real time */
    bool pin;                  /* place the dynamics, terrain and render threads (hwloc) */
    bool verbose;              /* print where the threads run (stderr), and the
                                  Engine panel's figures on exit */
    eng_mode mode;             /* the sim's fleet mode (default ENG_MODE_EQUATIONS) */
    int workers;               /* threads besides the dynamics thread (default 6:
                                  the six equation workers; serial ignores it) */
    bool auto_res;             /* terrain auto-resolution from the frame time (default on) */
    double ui_scale;           /* panels and text; 0: from the display (high-DPI) */
    bool loop;                 /* play a tape again from its start at its end */
    unsigned effects;          /* REN_FX_* bits the scene starts with (default all) */
    const char *start;         /* NULL, a bay landmark ("canyon_head", ...) or "X,Y" (m) */
    double start_heading;      /* rad from north, with start */
    /* DIS (docs/dis.md): with dis_on the window joins the exercise of `dis`
     * (the vehicle is published, other entities are drawn and listed in the
     * "dis" panel). The ui fills dis.origin from the world it loads unless
     * dis_origin_given, dis.marking from the vehicle unless given, and the
     * mass from the vehicle. */
    bool dis_on, dis_origin_given;
    net_def dis;
    int rt_priority;           /* SCHED_FIFO priority of the dynamics thread and its
                                  workers (default 10; 0: normal priority) */
    /* A mission (parsed by the caller; read-only, outliving the app): the
     * vehicle starts where it says and the gnc autopilot flies it, at
     * mission_rate_hz (0: 10 Hz), until the pilot takes over. Not with a
     * tape (the tape would fight the autopilot). */
    const gnc_mission *mission;
    double mission_rate_hz;
} ui_def;

ui_def ui_default_def(void);

typedef struct ui_app ui_app;

/* Load the vehicle and the world, start the sim and the terrain thread,
 * open the window (or the headless target), set up the renderer (when not
 * threaded). NULL with err set. */
ui_app *ui_create(const ui_def *def, char *err, size_t err_size);
void ui_destroy(ui_app *a);

/* Main thread: run until the window closes or `frames` frames have been
 * drawn (0 = no limit); then write `screenshot` (PNG) if not NULL. Fills
 * *median_ms with the median frame time when not NULL. Returns 0, or -1
 * with a message on stderr. */
int ui_run(ui_app *a, int frames, const char *screenshot, double *median_ms);

/* Main thread: poll the platform's events and handle them; false once a
 * quit was asked for. */
bool ui_pump(ui_app *a);
/* Main thread: one event (what ui_pump does for each). */
void ui_handle_event(ui_app *a, const ui_event *e);
/* Render thread (or the caller when not threaded): draw one frame.
 * Returns 0. */
int ui_frame(ui_app *a);
/* Render thread / caller: write the last frame as a PNG. */
int ui_screenshot(ui_app *a, const char *path, char *err, size_t err_size);

/* For tests and the CLI: the sim, the app's copy of the vehicle (kept in
 * step with every coefficient edit it sends), the renderer (NULL until the
 * render thread made it), the recording path in use, and whether a quit
 * was asked. */
eng_sim *ui_sim(ui_app *a);
const dyn_vehicle *ui_vehicle(const ui_app *a);
ren_ctx *ui_ren(ui_app *a);
/* "llvmpipe ..., OpenGL 4.5 ..." once a renderer was made (kept after it is gone). */
const char *ui_renderer_info(const ui_app *a);
const char *ui_recording(const ui_app *a); /* NULL when not recording */
bool ui_quit_requested(const ui_app *a);
/* The screen rectangle of a panel (x, y, w, h) and of row `row` of it, in
 * pixels; false when hidden. For tests that click on controls. */
bool ui_panel_rect(const ui_app *a, ui_panel_id p, int rect[4]);
bool ui_row_rect(const ui_app *a, ui_panel_id p, int row, int rect[4]);
/* The bar of a slider row (x, y, w, h); false when not a shown slider. */
bool ui_slider_rect(const ui_app *a, ui_panel_id p, int row, int rect[4]);
/* The panel drawn in front at (x, y) (the one a click goes to), or -1. */
int ui_panel_at(const ui_app *a, int x, int y);
/* Row index of a named row ("rudder", "record", "Xudot", ...), or -1. */
int ui_row_find(const ui_app *a, ui_panel_id p, const char *name);
/* The status line (the newest engine message or UI notice), and the
 * snapshot the last frame drew. */
const char *ui_status(const ui_app *a);
const eng_snapshot *ui_snapshot(const ui_app *a);
/* The faults panel's lines as drawn above the status bar (ui_faults.c):
 * the actuator faults in force, then the sensor faults struck (a replay's
 * marked as recorded, not applied); empty when none. */
void ui_faults_text(const ui_app *a, char *buf, size_t size);
/* Commands the UI has sent since create (for tests and the frames panel). */
unsigned long ui_commands_sent(const ui_app *a);
/* The DIS link (NULL without --dis) and the other entities the last frame
 * drew (render thread, or after ui_run returned). */
net_link *ui_dis_link(ui_app *a);
int ui_dis_remote_count(const ui_app *a);
/* Where the camera was for the last frame (world NED, m), and the window's
 * size in pixels as the app lays it out. */
void ui_camera_eye(const ui_app *a, double eye[3]);
void ui_size(const ui_app *a, int *width, int *height);
bool ui_playing(const ui_app *a);
bool ui_vsync(const ui_app *a); /* what the Vsync box shows */
/* The Engine panel's lines (mode, threads and placement, barrier rounds and
 * waits, CPU share, late steps and slip, frame age) as text, one per line,
 * from the last snapshot drawn: the panel and `pilot --verbose` on exit. */
void ui_engine_report(const ui_app *a, char *buf, size_t size);

/* The mission in the window (docs/pilot.md): the pilot's state published
 * with the snapshot the last frame drew, the last events, and where it
 * ended. ui_mission_get is false without a mission. */
/* The events kept between two frames: at a time scale of 1000 a frame may
 * come after dozens (a survey's legs); a report that kept 8 lost the rest
 * before any panel drew them. */
#define UI_MISSION_RECENT 64
typedef struct ui_mission_report {
    gnc_pilot pilot;       /* phase, step, references, navigator, manual */
    uint64_t base;         /* mission step of the sim's step 0 (the sim restarts
                              on Record and Stop; the mission's time goes on) */
    uint64_t step;         /* the mission step this report is of */
    long events_total;     /* events logged since the start */
    int recent_count;      /* the last ones, oldest first */
    gnc_event recent[UI_MISSION_RECENT];
    bool done;             /* the pilot reached GNC_PHASE_DONE ... */
    uint64_t done_step;    /* ... at this mission step (what `mission run` stops at) */
    dyn_state done_state;  /* the state there: `mission run`'s final state */
    gnc_contact_watch contacts; /* obstacle contacts: `collision` events, as mission run's */
    /* Issue 12: each sensor's good samples (taken, not dropped) and the
     * mission time the count last grew (-1: none yet), so that the Sensors
     * panel can say how old a value is; and the TAN particle cloud, copied
     * on the dynamics thread (the filter's arrays are its own): offsets
     * from the cloud's weighted mean (drawn about the estimate
     * pilot.nav.pos, which the mean becomes at each terrain update), every
     * k-th particle when the filter has more than UI_MISSION_PARTICLES. */
    long sensor_good[GNC_SENSOR_COUNT];
    double sensor_good_t[GNC_SENSOR_COUNT];
#define UI_MISSION_PARTICLES 1024
    int particle_count;    /* copied (0: no particle filter) */
    int particle_total;    /* the filter's particles */
    float particle_dxy[UI_MISSION_PARTICLES][2];
} ui_mission_report;
bool ui_mission_get(const ui_app *a, ui_mission_report *out);
/* The Mission panel's lines ("key\tvalue\n"), from the last report drawn. */
void ui_mission_panel_text(const ui_app *a, char *buf, size_t size);
/* The Sensors panel's lines ("key\tvalue\n"): each sensor's value as the
 * pilot last read it (from the last report drawn), dropouts and faults. */
void ui_sensors_panel_text(const ui_app *a, char *buf, size_t size);
/* The keys of the rows of a text panel (mission, sensors) whose value the
 * panel's width cuts, measured with the renderer's font, joined by ','
 * ("" when all fit); -1 without a renderer or for another panel. */
int ui_panel_cut_rows(const ui_app *a, ui_panel_id p, char *keys, size_t size);
/* The navigator's uncertainty ellipse from the 2x2 horizontal position
 * covariance [[pxx pxy] [pxy pyy]] (m^2, x north, y east) at the confidence `conf` (0..1) of a
 * 2-D Gaussian: semi-axes major >= minor (m) and the major axis's angle
 * from north towards east (rad, -pi/2..pi/2), from P's eigen-decomposition.
 * Returns false when it is not a finite covariance (a negative variance,
 * or |pxy| beyond sqrt(pxx pyy) by more than rounding). */
#define UI_NAV_CONFIDENCE 0.95
bool ui_nav_ellipse(double pxx, double pxy, double pyy, double conf, double *major, double *minor,
                    double *angle);
/* Headings as the panels show them: degrees in [0, 360) that "%.1f"
 * never prints as 360.0. */
double ui_heading_deg(double rad);
/* The rudder as the panels show it: "3.0 deg port", "1.5 deg stbd", or
 * "0.0 deg" with no side when it rounds to zero. */
void ui_rudder_text(double rad, char *buf, size_t size);
/* A signed angle (or rate) as the panels show it: rad in degrees with
 * `decimals` places and its sign ("+3.2", "-0.5"), and "0.0" when it
 * rounds to zero (never "-0.0"). Returns buf. */
const char *ui_signed_deg(double rad, int decimals, char *buf, size_t size);
/* One line for stdout on exit: the mission's outcome, or "" without one;
 * *aborted set when it was aborted. */
void ui_mission_summary(const ui_app *a, char *buf, size_t size, bool *aborted);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_UI_H */
