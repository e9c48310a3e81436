/* SPDX-License-Identifier: MIT
 * The thesis's panels (ch. VII.B-I): their rows (what the keyboard and the
 * mouse act on), their layout, and their drawing through render/'s 2-D
 * batch. Rows are rebuilt from the state whenever asked for: they are a
 * pure function of the app, so drawing (render thread) and hit-testing
 * (main thread) always agree. */
#include "ui_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *panel_names[UI_PANEL_COUNT] = {
    "master", "controls", "performance", "frames", "recorder", "velocities",
    "contour", "terrain", "coefficients", "forces", "dis", "engine", "mission", "sensors"};
static const char *panel_titles[UI_PANEL_COUNT] = {
    "Master selection", "Controls", "Performance", "Frames", "Recorder",
    "Velocities and accelerations", "Bottom contour", "Terrain", "Coefficients",
    "Force breakdown", "DIS exercise", "Engine threads", "Mission", "Sensors"};

const char *ui_panel_name(ui_panel_id p)
{
    return p >= 0 && p < UI_PANEL_COUNT ? panel_names[p] : "?";
}

ui_panel_id ui_panel_find(const char *name)
{
    for (int i = 0; i < UI_PANEL_COUNT; i++)
        if (strcmp(name, panel_names[i]) == 0)
            return (ui_panel_id)i;
    return UI_PANEL_COUNT;
}

int ui_row_h(const ui_app *a) { return a->line_h + 3; }
int ui_title_h(const ui_app *a) { return a->line_h + 6; }

/* ------------------------------------------------------------ rows */

static ui_row *add(ui_row *rows, int *n, ui_row_kind kind, int key, const char *name,
                   const char *label)
{
    ui_row *r = &rows[(*n)++];
    memset(r, 0, sizeof *r);
    r->kind = kind;
    r->key = key;
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->label, sizeof r->label, "%s", label);
    return r;
}

static const char *coef_groups[] = {"X", "Y", "Z", "K", "M", "N"};

int ui_panel_rows(const ui_app *a, ui_panel_id p, ui_row *rows)
{
    int n = 0;
    ui_row *r;
    switch (p) {
    case UI_PANEL_MASTER:
        for (int i = 1; i < UI_PANEL_COUNT; i++) {
            if (i == UI_PANEL_MISSION || i == UI_PANEL_SENSORS)
                continue; /* their keys are M and S: a row more and the master's
                             column no longer fits a 1024 x 600 window */
            r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_SHOW_PANEL + i, panel_names[i], panel_titles[i]);
            r->on = a->panel[i].visible;
            /* F2..F10 in this order; F11 is full screen, so the engine is
             * F12, and the DIS panel has no key. */
            if (i == UI_PANEL_ENGINE)
                snprintf(r->value, sizeof r->value, "F12");
            else if (i < 10)
                snprintf(r->value, sizeof r->value, "F%d", i + 1);
        }
        r = add(rows, &n, UI_ROW_ADJUST, UI_ACT_VIEW, "view", "View");
        snprintf(r->value, sizeof r->value, "%s", ren_view_name(a->view));
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_PAUSE, "pause", "Pause");
        r->on = a->paused;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_TRAIL, "trail", "Trail");
        r->on = a->trail;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_VSYNC, "vsync", "Vsync");
        r->on = a->vsync;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_HELP, "help", "Help (keys)");
        r->on = a->help;
        add(rows, &n, UI_ROW_BUTTON, UI_ACT_QUIT, "quit", "Quit");
        break;
    case UI_PANEL_CONTROLS: {
        static const struct {
            int act;
            const char *name, *label;
        } c[] = {{DYN_ACT_RPM, "rpm", "Propeller"},
                 {DYN_ACT_RUDDER, "rudder", "Rudder"},
                 {DYN_ACT_STERN, "stern", "Stern planes"},
                 {DYN_ACT_COUNT, "bow", "Bow planes"}};
        for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
            r = add(rows, &n, UI_ROW_SLIDER, c[i].act, c[i].name, c[i].label);
            int act = c[i].act == DYN_ACT_COUNT ? DYN_ACT_BOW_PORT : c[i].act;
            /* Playing a tape, the tape commands: show what is in force
             * (and what a fault holds). */
            const dyn_faults *f = &a->snap.faults;
            const bool held = f->struck && (act == DYN_ACT_RPM ? f->rpm_fraction < 1
                                                               : (f->held & (1u << act)) != 0);
            double v = a->playing || ui_mission_flying(a) || held ? a->snap.cmd.act[act]
                                                                  : a->cmd.act[act];
            r->frac = ui_slider_frac_of(a, c[i].act, v);
            if (act == DYN_ACT_RPM)
                snprintf(r->value, sizeof r->value, "%.0f rpm", v);
            else if (act == DYN_ACT_RUDDER)
                /* A positive rudder turns the vehicle to port (heading
                 * falls): the slider has starboard on the right. */
                ui_rudder_text(v, r->value, sizeof r->value);
            else {
                char deg[32];
                snprintf(r->value, sizeof r->value, "%s deg",
                         ui_signed_deg(v, 1, deg, sizeof deg));
            }
        }
        add(rows, &n, UI_ROW_BUTTON, UI_ACT_CENTRE, "centre", "Centre the fins (0)");
        add(rows, &n, UI_ROW_BUTTON, UI_ACT_ALL_STOP, "allstop", "All stop (Backspace)");
        break;
    }
    case UI_PANEL_RECORDER:
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_RECORD, "record", "Record (R)");
        r->on = a->recording;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_PLAY, "play", "Play (P)");
        r->on = a->playing;
        add(rows, &n, UI_ROW_BUTTON, UI_ACT_STOP, "stop", "Stop (X)");
        r = add(rows, &n, UI_ROW_ADJUST, UI_ACT_TAPE_SPEED, "speed", "Tape speed");
        snprintf(r->value, sizeof r->value, "x%g", a->time_scale);
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_LOOP, "loop", "Loop the tape");
        r->on = a->loop;
        r = add(rows, &n, UI_ROW_PATH, UI_ACT_TAPE_FILE, "tape", "Tape");
        /* What Play plays: the tape set, else the one just recorded. */
        snprintf(r->value, sizeof r->value, "%s",
                 a->tape_path[0] ? a->tape_path : a->record_path[0] ? a->record_path : "(none)");
        r = add(rows, &n, UI_ROW_PATH, UI_ACT_RECORD + 1000, "recfile", "Record to");
        snprintf(r->value, sizeof r->value, "%s", a->record_path[0] ? a->record_path : "(a new file)");
        break;
    case UI_PANEL_TERRAIN:
        r = add(rows, &n, UI_ROW_ADJUST, UI_ACT_HORIZON, "horizon", "Horizon (posts)");
        snprintf(r->value, sizeof r->value, "%d", a->tset.vtra.horizon);
        r = add(rows, &n, UI_ROW_ADJUST, UI_ACT_LEVELS, "levels", "Levels");
        snprintf(r->value, sizeof r->value, "%d", a->tset.vtra.levels);
        r = add(rows, &n, UI_ROW_ADJUST, UI_ACT_FINEST, "finest", "Finest step (posts)");
        snprintf(r->value, sizeof r->value, "%d", a->tset.vtra.max_res);
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_GRID, "grid", "Grid (G)");
        r->on = a->wire;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_CULL, "culling", "Culling");
        r->on = a->tset.cull;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_COLOUR, "colour", "Elevation colour");
        r->on = !a->plain;
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_AUTO, "auto", "Auto-resolution");
        r->on = a->tset.auto_res;
        if (a->tset.auto_res)
            snprintf(r->value, sizeof r->value, "%.1f ms: H %d, L %d", a->auto_target_ms,
                     a->chosen_h, a->chosen_l);
        r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_MORPH, "morph", "Morph bands");
        r->on = a->tset.vtra.morph;
        for (int f = 0; f < REN_FX_COUNT; f++) {
            static const char *fx_labels[REN_FX_COUNT] = {
                "Sun through the water", "Slope shading", "Depth contours",
                "Floor detail (motion)", "Marine snow", "Absorption (red first)",
                "Caustics", "Sea surface", "Vehicle detail levels"};
            char nm[24];
            snprintf(nm, sizeof nm, "fx-%s", ren_fx_name((ren_fx)f));
            r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_FX + f, nm, fx_labels[f]);
            r->on = (a->fx >> f) & 1u;
        }
        break;
    case UI_PANEL_COEFFICIENTS: {
        r = add(rows, &n, UI_ROW_PATH, UI_ACT_SAVE_VEHICLE, "save", "Save to");
        snprintf(r->value, sizeof r->value, "%s", a->vehicle_path);
        r = add(rows, &n, UI_ROW_PATH, UI_ACT_LOAD_VEHICLE, "load", "Load from");
        snprintf(r->value, sizeof r->value, "%s", a->vehicle_path);
        /* Added mass first (the dot coefficients, which the mass matrix is
         * made of), then X Y Z K M N, then geometry and options. */
        add(rows, &n, UI_ROW_HEADER, 0, "h-added", "Added mass");
        for (int i = 0; i < DYN_PARAM_COUNT; i++) {
            const char *nm = dyn_param_name((dyn_param_id)i);
            if (dyn_param_kind_of((dyn_param_id)i) == DYN_PK_COEF && strstr(nm, "dot")) {
                r = add(rows, &n, UI_ROW_PARAM, i, nm, nm);
                snprintf(r->value, sizeof r->value, "%.6g", a->veh.p[i]);
            }
        }
        for (int g = 0; g < 6; g++) {
            char h[24];
            snprintf(h, sizeof h, "h-%s", coef_groups[g]);
            char t[40];
            snprintf(t, sizeof t, "%s equation", coef_groups[g]);
            add(rows, &n, UI_ROW_HEADER, 0, h, t);
            for (int i = 0; i < DYN_PARAM_COUNT; i++) {
                const char *nm = dyn_param_name((dyn_param_id)i);
                if (dyn_param_kind_of((dyn_param_id)i) == DYN_PK_COEF && nm[0] == coef_groups[g][0] &&
                    !strstr(nm, "dot")) {
                    r = add(rows, &n, UI_ROW_PARAM, i, nm, nm);
                    snprintf(r->value, sizeof r->value, "%.6g", a->veh.p[i]);
                }
            }
        }
        add(rows, &n, UI_ROW_HEADER, 0, "h-geom", "Geometry and options");
        for (int i = 0; i < DYN_PARAM_COUNT; i++) {
            if (dyn_param_kind_of((dyn_param_id)i) != DYN_PK_COEF) {
                const char *nm = dyn_param_name((dyn_param_id)i);
                r = add(rows, &n, UI_ROW_PARAM, i, nm, nm);
                snprintf(r->value, sizeof r->value, "%.6g", a->veh.p[i]);
            }
        }
        break;
    }
    case UI_PANEL_MISSION:
        if (a->mission) {
            r = add(rows, &n, UI_ROW_TOGGLE, UI_ACT_AUTOPILOT, "autopilot",
                    "Autopilot flies (C take over, A hand back)");
            r->on = ui_mission_flying(a);
        }
        break;
    default:
        break;
    }
    return n;
}

/* Custom content height (charts, tables) under the rows. */
static int content_h(const ui_app *a, ui_panel_id p)
{
    const int lh = a->line_h;
    switch (p) {
    case UI_PANEL_PERFORMANCE: return 10 * lh + 6;
    case UI_PANEL_FRAMES: return 2 * (lh + ui_px(a, 54)) + 4;
    case UI_PANEL_VELOCITIES: return 6 * (lh + ui_px(a, 30)) + 4;
    case UI_PANEL_CONTOUR: return lh * 2 + ui_px(a, 120);
    case UI_PANEL_ENGINE: return ui_engine_lines(a) * lh + 6;
    case UI_PANEL_TERRAIN: return 3 * lh + 26;
    case UI_PANEL_COEFFICIENTS: return 3 * lh + 4;
    case UI_PANEL_FORCES: return (DYN_PART_COUNT + 3) * lh + 6;
    case UI_PANEL_RECORDER: return lh + 4;
    case UI_PANEL_DIS: return ui_dis_panel_content_h(a);
    case UI_PANEL_MISSION: return ui_mission_panel_content_h(a);
    case UI_PANEL_SENSORS: return ui_sensors_panel_content_h(a);
    default: return 0;
    }
}

int ui_panel_rows_shown(const ui_app *a, ui_panel_id p, int nrows)
{
    if (p != UI_PANEL_COEFFICIENTS)
        return nrows;
    /* As many as fit above the status bar, 18 at most. */
    const int room = a->height - ui_status_h(a) - ui_px(a, 10) - ui_title_h(a) - content_h(a, p) - 4;
    int k = room / ui_row_h(a);
    k = k > 18 ? 18 : k < 4 ? 4 : k;
    return nrows > k ? k : nrows;
}

int ui_panel_height(const ui_app *a, ui_panel_id p, int nrows)
{
    return ui_title_h(a) + ui_panel_rows_shown(a, p, nrows) * ui_row_h(a) + content_h(a, p) + 4;
}

/* ------------------------------------------------------------ drawing */

/* Panels are opaque: one over another must not mix their text. */
static const ren_rgba BG = {0.04f, 0.07f, 0.10f, 1.0f}, TITLE = {0.10f, 0.22f, 0.32f, 1.0f},
                      FG = {0.92f, 0.95f, 0.97f, 1}, DIM = {0.60f, 0.68f, 0.74f, 1},
                      ACC = {1.0f, 0.72f, 0.18f, 1}, SEL = {0.20f, 0.40f, 0.55f, 0.6f},
                      PEN2 = {0.35f, 0.85f, 1.0f, 1}, RED = {0.95f, 0.30f, 0.25f, 1};

static void text_right(ren_ctx *r, float x_right, float y, const char *s, ren_rgba c)
{
    ren_2d_text(r, x_right - ren_text_width(r, s), y, s, c);
}

/* Cut s to its tail, led by "...", so that it is at most `room` wide. */
static void fit_tail(const ren_ctx *r, char *s, float room)
{
    if (ren_text_width(r, s) <= room)
        return;
    size_t n = strlen(s);
    for (size_t k = 1; k < n; k++) {
        char tmp[540];
        snprintf(tmp, sizeof tmp, "...%s", s + k);
        if (ren_text_width(r, tmp) <= room || k + 1 == n) {
            memmove(s, tmp, strlen(tmp) + 1);
            return;
        }
    }
}

static void chart(ren_ctx *r, const ui_app *a, float x, float y, float w, float h, const ui_hist *h1,
                  const ui_hist *h2, const char *label, const char *unit, bool symmetric)
{
    float lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < UI_HIST; i++) {
        for (int k = 0; k < 2; k++) {
            const ui_hist *hh = k ? h2 : h1;
            if (!hh)
                continue;
            float v = hh->v[i];
            if (isfinite(v)) {
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
        }
    }
    if (!(hi >= lo))
        lo = 0, hi = 1;
    if (symmetric) {
        float m = fabsf(lo) > fabsf(hi) ? fabsf(lo) : fabsf(hi);
        lo = -m, hi = m;
    }
    if (hi - lo < 1e-6f) {
        hi += 0.5f;
        lo -= 0.5f;
    }
    ren_2d_rect(r, x, y, w, h, (ren_rgba){0, 0, 0, 0.45f});
    if (lo < 0 && hi > 0) {
        float zy = y + h - (0 - lo) / (hi - lo) * h;
        ren_2d_line(r, x, zy, x + w, zy, 1, (ren_rgba){0.4f, 0.45f, 0.5f, 0.8f});
    }
    ren_2d_strip(r, x, y, w, h, h1->v, UI_HIST, h1->head, lo, hi, ACC);
    if (h2)
        ren_2d_strip(r, x, y, w, h, h2->v, UI_HIST, h2->head, lo, hi, PEN2);
    char buf[96];
    float last = h1->v[(h1->head + UI_HIST - 1) % UI_HIST];
    snprintf(buf, sizeof buf, "%s %.3g %s", label, (double)last, unit);
    ren_2d_text(r, x + 3, y - a->line_h, buf, FG);
    snprintf(buf, sizeof buf, "%.3g..%.3g", (double)lo, (double)hi);
    text_right(r, x + w - 2, y - a->line_h, buf, DIM);
}

static void draw_custom(ui_app *a, ui_panel_id p, float x, float y, float w)
{
    ren_ctx *r = a->ren;
    const int lh = a->line_h;
    const eng_snapshot *s = &a->snap;
    char buf[160];
    switch (p) {
    case UI_PANEL_PERFORMANCE: {
        const double spd = sqrt(s->state.nu[0] * s->state.nu[0] + s->state.nu[1] * s->state.nu[1] +
                                s->state.nu[2] * s->state.nu[2]);
        const double floor = ui_floor_depth(a, s->state.pos[0], s->state.pos[1]);
        struct {
            const char *k;
            char v[64];
        } L[10];
        int n = 0;
#define LINE(key, ...) (L[n].k = key, snprintf(L[n].v, sizeof L[n].v, __VA_ARGS__), n++)
        LINE("Speed", "%.2f kn (%.2f m/s)", spd / 0.514444, spd);
        LINE("Propeller", "%.0f rpm", s->state.act[DYN_ACT_RPM]);
        LINE("Depth", "%.2f m", s->state.pos[2]);
        if (isfinite(floor))
            LINE("Floor clearance", "%.1f m (floor %.1f m)", floor - s->state.pos[2], floor);
        else
            LINE("Floor clearance", "off the grid");
        LINE("Heading", "%.1f deg", ui_heading_deg(s->heading));
        char deg[32];
        LINE("Pitch", "%s deg", ui_signed_deg(s->theta, 1, deg, sizeof deg));
        LINE("Roll", "%s deg", ui_signed_deg(s->phi, 1, deg, sizeof deg));
        LINE("Position", "N %.1f  E %.1f m", s->state.pos[0], s->state.pos[1]);
        LINE("Sim time", "%.2f s%s", s->t, s->paused ? " (paused)" : "");
        LINE("Real-time factor", "%.2f (scale %g)", s->real_time_factor, a->time_scale);
#undef LINE
        for (int i = 0; i < n; i++) {
            ren_2d_text(r, x + 6, y + i * lh, L[i].k, DIM);
            text_right(r, x + w - 6, y + i * lh, L[i].v, FG);
        }
        break;
    }
    case UI_PANEL_FRAMES:
        chart(r, a, x + 4, y + lh, w - 8, (float)ui_px(a, 50), &a->h_dt, NULL, "Frame time", "ms", false);
        chart(r, a, x + 4, y + 2 * lh + (float)ui_px(a, 58), w - 8, (float)ui_px(a, 50), &a->h_fps, NULL,
              "Frame rate", "fps", false);
        break;
    case UI_PANEL_VELOCITIES: {
        static const char *nm[6] = {"u", "v", "w", "p", "q", "r"};
        static const char *un[6] = {"m/s", "m/s", "m/s", "deg/s", "deg/s", "deg/s"};
        for (int i = 0; i < 6; i++) {
            chart(r, a, x + 4, y + lh + (float)(i * (lh + ui_px(a, 30))), w - 8, (float)ui_px(a, 26),
                  &a->h_vel[i], &a->h_acc[i], nm[i], un[i], i != 0);
        }
        break;
    }
    case UI_PANEL_CONTOUR: {
        /* Depth grows downwards: chart the negated values. */
        ui_hist dv = a->h_depth, fv = a->h_floor;
        for (int i = 0; i < UI_HIST; i++) {
            dv.v[i] = -dv.v[i];
            fv.v[i] = -fv.v[i];
        }
        const float ch = (float)ui_px(a, 116);
        chart(r, a, x + 4, y + lh, w - 8, ch, &dv, &fv, "Vehicle", "m (-depth)", false);
        float fl = a->h_floor.v[(a->h_floor.head + UI_HIST - 1) % UI_HIST];
        snprintf(buf, sizeof buf, "floor %.1f m", (double)fl);
        ren_2d_text(r, x + 6, y + lh + ch + 4, buf, PEN2);
        ren_2d_text(r, x + w / 2, y + lh + ch + 4, "vehicle", ACC);
        break;
    }
    case UI_PANEL_TERRAIN:
        snprintf(buf, sizeof buf, "mesh: %zu triangles, built in %.1f ms", a->mesh_tris,
                 a->mesh_build_ms);
        ren_2d_text(r, x + 6, y, a->have_grid ? buf : "no terrain in this world", DIM);
        /* The legend of the colours the scene uses (depth, m). */
        ren_2d_legend(r, x + 6, y + lh + 2, w - 48, 12, 0,
                      a->have_grid && a->world.grid.emin < -10 ? -a->world.grid.emin : 100, DIM);
        text_right(r, x + w - 6, y + lh + 2, "m", DIM);
        break;
    case UI_PANEL_COEFFICIENTS:
        snprintf(buf, sizeof buf, "M diag X %.0f  Y %.0f  Z %.0f", a->veh.mass_matrix[0][0],
                 a->veh.mass_matrix[1][1], a->veh.mass_matrix[2][2]);
        ren_2d_text(r, x + 6, y, buf, DIM);
        snprintf(buf, sizeof buf, "       K %.0f  M %.0f  N %.0f", a->veh.mass_matrix[3][3],
                 a->veh.mass_matrix[4][4], a->veh.mass_matrix[5][5]);
        ren_2d_text(r, x + 6, y + lh, buf, DIM);
        snprintf(buf, sizeof buf, "cond %.3g, M^-1[0][0] %.4g", a->veh.mass_cond,
                 a->veh.mass_inverse[0][0]);
        y += lh;
        ren_2d_text(r, x + 6, y + lh, buf, DIM);
        break;
    case UI_PANEL_FORCES: {
        static const char *parts[] = {"N-E", "ang-ang", "lin-ang", "lin-lin",
                                      "x-flow", "hydrost", "contact"};
        static const char *ax[DYN_AXIS_COUNT] = {"X", "Y", "Z", "K", "M", "N"};
        const float c0 = x + 64, cw = (w - 70) / 6;
        for (int j = 0; j < DYN_AXIS_COUNT; j++)
            text_right(r, c0 + (j + 1) * cw - 4, y, ax[j], ACC);
        for (int i = 0; i <= DYN_PART_COUNT; i++) {
            float yy = y + (i + 1) * lh;
            const char *pn = i == DYN_PART_COUNT ? "total"
                             : i < (int)(sizeof parts / sizeof parts[0]) ? parts[i]
                                                                          : dyn_part_name((dyn_part)i);
            ren_2d_text(r, x + 6, yy, pn, i < DYN_PART_COUNT ? DIM : FG);
            for (int j = 0; j < DYN_AXIS_COUNT; j++) {
                double v = i < DYN_PART_COUNT ? s->forces.part[j][i] : s->forces.tau[j];
                snprintf(buf, sizeof buf, "%.1f", v);
                text_right(r, c0 + (j + 1) * cw - 4, yy, buf, i < DYN_PART_COUNT ? FG : ACC);
            }
        }
        ren_2d_text(r, x + 6, y + (DYN_PART_COUNT + 2) * lh, "N and N m at the start of the step", DIM);
        break;
    }
    case UI_PANEL_DIS:
        ui_dis_panel_draw(a, x, y, w);
        break;
    case UI_PANEL_MISSION:
        ui_mission_panel_draw(a, x, y, w);
        break;
    case UI_PANEL_SENSORS:
        ui_sensors_panel_draw(a, x, y, w);
        break;
    case UI_PANEL_RECORDER:
        ren_2d_text(r, x + 6, y, a->recording ? "recording" : a->playing ? "playing" : "idle",
                    a->recording ? RED : DIM);
        break;
    case UI_PANEL_ENGINE: {
        static char rep[2048];
        ui_engine_report(a, rep, sizeof rep);
        int i = 0;
        for (char *line = rep; *line; i++) {
            char *nl = strchr(line, '\n'), *tab = strchr(line, '\t');
            if (nl)
                *nl = '\0';
            if (tab && (!nl || tab < nl)) {
                *tab = '\0';
                ren_2d_text(r, x + 6, y + (float)(i * lh), line, DIM);
                text_right(r, x + w - 6, y + (float)(i * lh), tab + 1, FG);
            }
            if (!nl)
                break;
            line = nl + 1;
        }
        break;
    }
    default:
        break;
    }
}

static void draw_panel(ui_app *a, ui_panel_id p)
{
    ren_ctx *r = a->ren;
    static ui_row rows[UI_MAX_ROWS]; /* render thread only */
    const ui_panel *pn = &a->panel[p];
    const int n = ui_panel_rows(a, p, rows);
    const int shown = ui_panel_rows_shown(a, p, n);
    const int h = ui_panel_height(a, p, n), th = ui_title_h(a), rh = ui_row_h(a);
    const float x = (float)pn->x, y = (float)pn->y, w = (float)pn->w;
    ren_2d_rect(r, x, y, w, (float)h, BG);
    ren_2d_rect(r, x, y, w, (float)th, a->focus == (int)p ? SEL : TITLE);
    ren_2d_text(r, x + 6, y + 3, panel_titles[p], FG);
    ren_2d_text(r, x + w - 14, y + 3, "x", DIM);
    int first = p == UI_PANEL_COEFFICIENTS ? pn->scroll : 0;
    for (int k = 0; k < shown; k++) {
        int i = first + k;
        if (i >= n)
            break;
        const ui_row *row = &rows[i];
        float ry = y + th + (float)(k * rh);
        if (a->focus == (int)p && pn->sel == i)
            ren_2d_rect(r, x + 2, ry, w - 4, (float)rh, SEL);
        const bool editing = a->editing && a->edit_panel == (int)p && a->edit_row == i;
        switch (row->kind) {
        case UI_ROW_HEADER:
            ren_2d_text(r, x + 6, ry + 1, row->label, ACC);
            break;
        case UI_ROW_SLIDER: {
            ren_2d_text(r, x + 6, ry + 1, row->label, FG);
            float sx, sw, sy = ry + 3, sh = (float)rh - 6;
            ui_slider_span(a, p, &sx, &sw);
            ren_2d_rect(r, sx, sy, sw, sh, (ren_rgba){0.15f, 0.2f, 0.25f, 0.9f});
            ren_2d_rect(r, sx + sw / 2 - 0.5f, sy, 1, sh, DIM);
            float kx = sx + sw * (float)row->frac;
            float x0 = kx < sx + sw / 2 ? kx : sx + sw / 2, x1 = kx < sx + sw / 2 ? sx + sw / 2 : kx;
            ren_2d_rect(r, x0, sy + 2, x1 - x0, sh - 4, (ren_rgba){0.9f, 0.6f, 0.15f, 0.7f});
            ren_2d_rect(r, kx - 2, sy - 1, 4, sh + 2, ACC);
            /* The value right of the bar, never on it. */
            text_right(r, x + w - 6, ry + 1, row->value, FG);
            break;
        }
        case UI_ROW_TOGGLE:
            ren_2d_frame(r, x + 6, ry + 4, (float)rh - 8, (float)rh - 8, 1, FG);
            if (row->on)
                ren_2d_rect(r, x + 9, ry + 7, (float)rh - 14, (float)rh - 14, ACC);
            ren_2d_text(r, x + (float)rh + 2, ry + 1, row->label, FG);
            text_right(r, x + w - 6, ry + 1, row->value, DIM);
            break;
        case UI_ROW_BUTTON:
            ren_2d_rect(r, x + 6, ry + 2, w - 12, (float)rh - 4, (ren_rgba){0.18f, 0.28f, 0.36f, 0.9f});
            ren_2d_text(r, x + 12, ry + 1, row->label, FG);
            break;
        case UI_ROW_ADJUST:
            ren_2d_text(r, x + 6, ry + 1, row->label, FG);
            text_right(r, x + w - 6, ry + 1, "<  >", DIM);
            text_right(r, x + w - 40, ry + 1, row->value, FG);
            break;
        case UI_ROW_PARAM:
        case UI_ROW_PATH:
        {
            ren_2d_text(r, x + 6, ry + 1, row->label, row->kind == UI_ROW_PARAM ? FG : DIM);
            /* The value (or the text being typed) right of the label: its
             * tail when it is too long, so the label is never overdrawn. */
            const float vx = x + 12 + ren_text_width(r, row->label), room = x + w - 6 - vx;
            char eb[530];
            snprintf(eb, sizeof eb, "%s%s", editing ? a->edit_buf : row->value, editing ? "_" : "");
            fit_tail(r, eb, room);
            if (editing)
                ren_2d_rect(r, vx - 3, ry + 1, x + w - vx, (float)rh - 2, (ren_rgba){0.3f, 0.25f, 0.05f, 0.9f});
            text_right(r, x + w - 6, ry + 1, eb, editing ? ACC : FG);
        }
            break;
        }
    }
    if (p == UI_PANEL_COEFFICIENTS && n > shown) {
        /* Scroll bar. */
        float by = y + th, bh = (float)(shown * rh);
        ren_2d_rect(r, x + w - 4, by + bh * (float)first / (float)n, 3,
                    bh * (float)shown / (float)n, DIM);
    }
    draw_custom(a, p, x, y + th + (float)(shown * rh) + 2, w);
}

static const char *help_lines[] = {
    "Flying",
    "  Left / Right      rudder: turn to port / starboard, 2 deg a press",
    "  Up / Down         stern planes (dive / climb)",
    "  PgUp / PgDn       bow planes (nose up / down)",
    "  + / -             propeller rpm +- 50    Backspace  all stop   0  centre fins",
    "  Space  pause      .  single step         [ / ]  tape speed / 2, x 2",
    "Views",
    "  1 orbit (AUV-centre)   2 detached   3 cockpit   4 satellite",
    "  I / K latitude   J / L longitude   U / O distance   Q / E twist   (Shift: coarse)",
    "  Right-drag: orbit   wheel: distance",
    "Panels",
    "  F2..F10, F12 show/hide panels   Tab  focus next panel (Up/Down, Left/Right, Return)",
    "  drag a title bar to move a panel, its x hides it; click rows to act",
    "  Return on a coefficient: type a value, Return sends it (Escape cancels)",
    "Missions (pilot --mission F)",
    "  C  take over: fly by hand     A  hand back to the autopilot",
    "  M  mission panel              S  sensors panel",
    "Faults",
    "  F then 1..8  strike one: 1-3 rudder / stern / bow planes jammed where they are,",
    "  4-6 those fins lost, 7 propeller lost, 8 propeller at 50% (written on the tape)",
    "  mission: the autopilot is told; D C A S  no depth, compass, altimeter, sonar",
    "Recorder and more",
    "  R record   P play   X stop   G grid   T trail   V vsync   F11 full screen",
    "  Gamepad: left stick rudder / stern planes, right stick bow planes, triggers rpm",
    "  F1 or H  this help      Esc  quit",
};

void ui_panels_draw(ui_app *a)
{
    ren_ctx *r = a->ren;
    for (int k = 0; k < UI_PANEL_COUNT; k++) /* back to front */
        if (a->panel[a->zorder[k]].visible)
            draw_panel(a, (ui_panel_id)a->zorder[k]);
    /* Status bar. */
    const int lh = a->line_h;
    char buf[400];
    float by = (float)(a->height - ui_status_h(a));
    ren_2d_rect(r, 0, by, (float)a->width, (float)ui_status_h(a), (ren_rgba){0, 0, 0, 0.8f});
    snprintf(buf, sizeof buf, "%s view | t %.1f s | %s%s%s | F1 help", ren_view_name(a->view),
             a->snap.t, a->paused ? "PAUSED | " : "",
             a->recording ? "REC | " : a->playing ? "PLAY | " : "", a->status[0] ? a->status : "ready");
    ren_2d_text(r, 6, by + 3, buf, FG);
    ui_faults_draw(a); /* the faults in force, the fault keys when armed */
    if (a->help) {
        const int n = (int)(sizeof help_lines / sizeof help_lines[0]);
        float w = (float)ui_px(a, 640), h = (float)(n * lh + 16);
        if (w > (float)a->width - 8)
            w = (float)a->width - 8;
        float x = ((float)a->width - w) / 2, y = ((float)a->height - h) / 2;
        ren_2d_rect(r, x, y, w, h, (ren_rgba){0.02f, 0.04f, 0.06f, 0.92f});
        ren_2d_frame(r, x, y, w, h, 1, ACC);
        for (int i = 0; i < n; i++)
            ren_2d_text(r, x + 10, y + 8 + (float)(i * lh), help_lines[i],
                        help_lines[i][0] == ' ' ? FG : ACC);
    }
}
