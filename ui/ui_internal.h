/* SPDX-License-Identifier: MIT
 * ui/ internals: the app state shared by ui_app.c (sim, terrain, threads,
 * input, frames) and ui_panels.c (rows, layout, drawing). */
#ifndef AUVSIM_UI_INTERNAL_H
#define AUVSIM_UI_INTERNAL_H

#include "ui.h"
#include "ui_platform.h"
#include "wld.h"

#include <pthread.h>
#include <stdatomic.h>

#define UI_HIST 240 /* samples per strip chart */

typedef enum ui_row_kind {
    UI_ROW_HEADER, /* a group title, not selectable */
    UI_ROW_SLIDER, /* an actuator: key = dyn_actuator (DYN_ACT_COUNT = both bow planes) */
    UI_ROW_TOGGLE, /* key = action */
    UI_ROW_BUTTON, /* key = action */
    UI_ROW_ADJUST, /* key = action; left/right or click halves change it */
    UI_ROW_PARAM,  /* key = dyn_param_id; click / Return edits the value */
    UI_ROW_PATH,   /* key = action; click / Return edits a path, Return acts */
} ui_row_kind;

typedef struct ui_row {
    ui_row_kind kind;
    int key;
    char name[24];  /* what ui_row_find matches */
    char label[64]; /* what is drawn */
    char value[520]; /* paths whole: drawn by their tail when too long */
    bool on;        /* toggles */
    double frac;    /* sliders: 0..1 */
} ui_row;

#define UI_MAX_ROWS (DYN_PARAM_COUNT + 24)

typedef struct ui_panel {
    int x, y, w;
    bool visible;
    bool moved; /* dragged by the user: the layout keeps it (inside the window) */
    int scroll; /* first row shown (coefficients) */
    int sel;    /* keyboard selection */
} ui_panel;

/* Actions of toggle / button / adjust / path rows. */
enum {
    UI_ACT_SHOW_PANEL = 0, /* + ui_panel_id */
    UI_ACT_HELP = 100,
    UI_ACT_VIEW,
    UI_ACT_PAUSE,
    UI_ACT_QUIT,
    UI_ACT_CENTRE,
    UI_ACT_ALL_STOP,
    UI_ACT_RECORD,
    UI_ACT_PLAY,
    UI_ACT_STOP,
    UI_ACT_TAPE_SPEED,
    UI_ACT_TAPE_FILE,
    UI_ACT_HORIZON,
    UI_ACT_LEVELS,
    UI_ACT_FINEST,
    UI_ACT_GRID,
    UI_ACT_CULL,
    UI_ACT_COLOUR,
    UI_ACT_AUTO,
    UI_ACT_MORPH,
    UI_ACT_SAVE_VEHICLE,
    UI_ACT_LOAD_VEHICLE,
    UI_ACT_TRAIL,
    UI_ACT_VSYNC,
    UI_ACT_LOOP,
    UI_ACT_AUTOPILOT, /* the Mission panel: on hands back, off takes over */
    UI_ACT_FX = 200, /* + ren_fx: toggle that effect */
};

typedef struct ui_hist {
    float v[UI_HIST];
    int head; /* oldest */
} ui_hist;

struct ui_app {
    ui_def def;
    ui_platform *plat;
    ren_ctx *ren;
    eng_render *rthread;
    pthread_mutex_t lock; /* panel state, sim pointer, snapshot copy */

    /* the world */
    dyn_vehicle veh;          /* kept in step with every edit sent */
    dyn_vehicle_doc *doc;
    char vehicle_path[512];
    wld_world world;          /* the env the sim steps in; world.grid the sea floor */
    bool have_grid, pool;     /* read off world.kind */
    eng_terrain *terrain;
    eng_terrain_settings tset;
    dyn_tape tape;
    bool have_tape;

    /* the sim */
    eng_sim *sim;
    eng_snapshot snap;      /* newest copy (render thread writes, under lock) */
    bool have_snap;
    /* Constraint messages on the status line (issue 8): a contact's onset,
     * and a command first beyond its actuator's limit. Render thread,
     * under lock. */
    bool was_contact;
    unsigned clip_mask;
    dyn_command cmd;        /* what the UI commanded */
    double time_scale;
    bool paused;
    bool recording, playing;
    bool fault_armed;       /* F was pressed: a digit strikes a fault (ui_faults.c) */
    unsigned sensor_seen;   /* render thread: the sensor faults already on the status line */
    char record_path[512];
    char tape_path[512];
    unsigned long commands_sent;
    char status[256];
    struct ui_dis *dis;     /* the DIS link and what it heard (ui_dis.c), or NULL */
    struct ui_mission *mission; /* the mission the autopilot flies (ui_mission.c), or NULL */
    bool loop;            /* play the tape again at its end */
    bool tape_ended;      /* render thread saw the replay's sim finish (under lock) */
    double tape_end_t;
    double def_dt;        /* the sim's step, s */
    bool hold;            /* the sim waits (paused) for the first frame */
    bool drawn_first;     /* render thread: a frame is drawn (under lock) */

    /* view */
    ren_view view;
    ren_orbit orbit;
    ren_pos detached_eye;
    bool have_detached;
    ren_pos last_eye;
    bool trail, vsync, fullscreen, wire, plain;
    unsigned fx; /* REN_FX_* bits (the Terrain panel's effect toggles) */
    bool vsync_applied;
    bool vsync_wanted; /* the last request: frames are paced at 60 Hz when set,
                          even where the driver does not wait (Xvfb) */

    /* panels and input */
    ui_panel panel[UI_PANEL_COUNT];
    int zorder[UI_PANEL_COUNT]; /* drawing order: the last is in front */
    double scale;               /* UI scale (high-DPI) */
    int focus;              /* focused panel, or -1 */
    bool help;
    int line_h;
    int width, height;
    int drag_panel, drag_dx, drag_dy; /* -1: none */
    int drag_slider_panel, drag_slider_row;
    bool orbit_drag;
    bool editing;
    int edit_panel, edit_row;
    char edit_buf[520];
    float axis[6];
    bool quit;

    /* render thread */
    ui_hist h_dt, h_fps, h_vel[6], h_acc[6], h_depth, h_floor;
    double prop_angle, last_t;
    uint64_t last_step;
    double frame_ms[4096];
    int frames_done, frames_target;
    const char *shot_path;
    int shot_rc;
    double last_frame_s;
    uint64_t mesh_gen;
    size_t mesh_tris;
    double mesh_build_ms;
    int chosen_h, chosen_l;
    atomic_bool render_done;
    char ren_info[256];
    /* The Engine panel (under lock): the render thread's age of the
     * snapshot it drew, its frame time, and the placements the main thread
     * copied from the engine. */
    double frame_age_ms, frame_ms_ema;
    char place_fleet[640], place_terrain[160], place_render[160];
    double auto_target_ms;
    int layout_overlaps; /* shown panels the layout found no free place for */
};

/* ui_dis.c: the DIS exercise in the window. open before the sim starts (the
 * sim's fleet hook publishes), close after it stopped. */
int ui_dis_open(ui_app *a, char *err, size_t err_size);
void ui_dis_close(ui_app *a);
void ui_dis_sim_def(ui_app *a, eng_sim_def *d);
/* After the previous sim was joined: the new one (made with d) publishes. */
void ui_dis_sim_started(ui_app *a, const eng_sim_def *d);
/* Render thread: take the newest remote table, dead-reckon it to now and
 * put the other vehicles into the scene. */
void ui_dis_frame(ui_app *a, ren_scene *sc);
int ui_dis_panel_content_h(const ui_app *a);
void ui_dis_panel_draw(ui_app *a, float x, float y, float w);

/* ui_mission.c: the mission in the window. create after the world is
 * loaded (it sets the world's current and the start), before the first
 * sim; sim_def installs the autopilot in each new sim (from the state the
 * last snapshot drew, so the mission's time goes on across restarts);
 * take copies the report out of a fresh snapshot (render thread, lock
 * held). */
int ui_mission_create(ui_app *a, dyn_state *init, dyn_command *cmd, char *err, size_t err_size);
void ui_mission_destroy(ui_app *a);
void ui_mission_sim_def(ui_app *a, eng_sim_def *d);
void ui_mission_sim_started(ui_app *a); /* after the new sim was made with d */
void ui_mission_take(ui_app *a, const eng_snapshot *s);
/* Whether the autopilot has the commands (as the pilot last asked). */
bool ui_mission_flying(const ui_app *a);
/* Take over (manual) or hand back: an ENG_CMD_CONTROL to the sim. Main thread. */
void ui_mission_set_manual(ui_app *a, bool manual);
/* Tell the autopilot of a fault struck by a key (gnc_fault_kind, value as
 * gnc_fault.value): false without a mission or when the queue is full. */
bool ui_mission_strike_fault(ui_app *a, int kind, double value);
int ui_mission_panel_content_h(const ui_app *a);
void ui_mission_panel_draw(ui_app *a, float x, float y, float w);
/* The path, the waypoints and the navigator's estimate over the scene or
 * the map, in the 2-D batch (render thread, lock held). */
void ui_mission_draw_path(ui_app *a, const ren_scene *sc);
/* The report of the snapshot drawn (lock held, or the app's only thread),
 * NULL without a mission. */
const ui_mission_report *ui_mission_view(const ui_app *a);

/* ui_sensors.c: the Sensors panel (issue 12), from the mission's report. */
int ui_sensors_panel_content_h(const ui_app *a);
void ui_sensors_panel_draw(ui_app *a, float x, float y, float w);

/* ui_navdraw.c: the navigator's estimate and its uncertainty (the 95 %
 * ellipse of its position covariance, the TAN particle cloud) over the
 * scene or the map, in the 2-D batch (render thread, lock held). */
void ui_nav_draw(ui_app *a, const ren_camera *c, const ui_mission_report *r);
/* The ellipse (UI_NAV_CONFIDENCE) of the covariance navigator n states;
 * false when it states none (truth) or it is not a covariance. */
bool ui_nav_cov_ellipse(const gnc_nav *n, double *major, double *minor, double *angle);

/* ui_text.c: "key\tvalue\n" panel lines: append one, draw them (values cut
 * with "..." at the panel's edge), list the keys of the rows cut. */
void ui_kv_put(char *buf, size_t size, size_t *len, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
float ui_kv_key_w(const ui_app *a);
void ui_kv_draw(ui_app *a, char *text, float x, float y, float w);
int ui_kv_cut(const ui_app *a, const char *text, float w, char *keys, size_t size);

/* ui_faults.c: faults from the keyboard. ui_faults_key takes F and the
 * digit after it (true when it used the key; main thread, lock held);
 * ui_faults_draw shows the faults in force and, when armed, the keys
 * (render thread, lock held, in the 2-D batch). */
bool ui_faults_key(ui_app *a, int k);
void ui_faults_strike(ui_app *a, int kind);
void ui_faults_draw(ui_app *a);
/* After a fresh snapshot (render thread, lock held): a sensor fault that
 * the replay (or a key) just struck goes on the status line. */
void ui_faults_note(ui_app *a);

/* ui_panels.c */
int ui_panel_rows(const ui_app *a, ui_panel_id p, ui_row *rows);
int ui_panel_height(const ui_app *a, ui_panel_id p, int nrows);
int ui_panel_rows_shown(const ui_app *a, ui_panel_id p, int nrows);
void ui_panels_draw(ui_app *a);
/* ui_map.c: the satellite map's furniture (vehicle arrow, track, scale bar,
 * legend), drawn in the 2-D batch over the scene (render thread). */
void ui_map_draw(ui_app *a, const ren_scene *sc);
int ui_row_h(const ui_app *a);
int ui_title_h(const ui_app *a);

/* ui_layout.c: lengths scaled for the display, the column layout, front
 * to back order, slider geometry. Callers hold a->lock (or are alone). */
int ui_px(const ui_app *a, double v);
int ui_panel_width(const ui_app *a, ui_panel_id p);
int ui_status_h(const ui_app *a);
void ui_layout(ui_app *a);
void ui_layout_clamp(ui_app *a, int p);
/* Shown panels left over another by the last ui_layout (no free place). */
int ui_layout_overlaps(const ui_app *a);
void ui_raise(ui_app *a, int p);
void ui_show_panel(ui_app *a, int p, bool on);
void ui_slider_span(const ui_app *a, int panel, float *sx, float *sw);
double ui_slider_frac_of(const ui_app *a, int key, double v);
double ui_slider_value_of(const ui_app *a, int key, double frac);

/* ui_engine.c */
int ui_engine_lines(const ui_app *a);

/* ui_app.c */
void ui_act(ui_app *a, ui_panel_id p, const ui_row *row, int dir, double frac);
/* The floor under x, y for drawing: NAN off the grid, and in a tiles:DIR
 * world where the cell is not resident (the render thread never waits). */
double ui_floor_depth(const ui_app *a, double x, double y);
void ui_camera_keep(const ui_app *a, ren_pos *eye, const double vehicle[3]);

#endif
