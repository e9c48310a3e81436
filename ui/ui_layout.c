/* SPDX-License-Identifier: MIT
 * Where the panels go (issue 14 "panels that fit", issue 19 item 3): a
 * column layout computed from each panel's real height, redone on every
 * resize, in any window down to 1024 x 600; panels the user dragged keep
 * their place but are kept inside the window; the panel last opened,
 * clicked or dragged is drawn in front and answers the mouse first; every
 * length scales with the UI scale (high-DPI displays).
 *
 * The columns: from the left, master + recorder, then controls + mission
 * + terrain + engine; from the right, performance + frames + contour, then
 * velocities + forces + DIS exercise, with coefficients over the velocities' column. A
 * panel that does not fit under the ones above it in its column starts a
 * new column further in. Hidden panels are placed too, so that showing one
 * puts it where the layout says.
 *
 * The columns meet in the middle when many panels are shown (--panels all
 * at 1280 x 720: the left columns run into the right ones), so a second
 * pass takes the shown panels back to front (the one opened last is in
 * front) and moves each that would lie over one before it to the free
 * place nearest its column's, if the window has one; a panel for which it
 * has none goes where it covers the least of the others, and the status
 * line says how many lie over others (ui_layout_overlaps). Every panel at
 * once does not fit 1280 x 720: their areas add up to more than the
 * window's. Panels the user dragged are
 * left where they were put and are not avoided: the user chose that. */
#include "ui_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int ui_px(const ui_app *a, double v) { return (int)lround(v * (a->scale > 0 ? a->scale : 1.0)); }

int ui_panel_width(const ui_app *a, ui_panel_id p)
{
    switch (p) {
    case UI_PANEL_MASTER:
    case UI_PANEL_RECORDER: return ui_px(a, 250);
    case UI_PANEL_CONTROLS: return ui_px(a, 330);
    case UI_PANEL_FORCES: return ui_px(a, 440);
    case UI_PANEL_ENGINE: return ui_px(a, 440);
    case UI_PANEL_DIS: return ui_px(a, 420);
    case UI_PANEL_MISSION: return ui_px(a, 340);
    case UI_PANEL_SENSORS: return ui_px(a, 360);
    default: return ui_px(a, 300);
    }
}

int ui_status_h(const ui_app *a) { return a->line_h + 6; }

/* The lowest y a panel's bottom may reach: above the status bar. */
static int bottom(const ui_app *a) { return a->height - ui_status_h(a) - ui_px(a, 4); }

static int height_of(const ui_app *a, ui_panel_id p)
{
    static ui_row rows[UI_MAX_ROWS]; /* callers hold a->lock */
    return ui_panel_height(a, p, ui_panel_rows(a, p, rows));
}

typedef struct column_group {
    bool right;   /* anchored to the right edge */
    bool overlay; /* starts in the previous group's first column */
    int n;
    ui_panel_id p[4];
} column_group;

static const column_group groups[] = {
    {false, false, 2, {UI_PANEL_MASTER, UI_PANEL_RECORDER}},
    {false, false, 4, {UI_PANEL_CONTROLS, UI_PANEL_MISSION, UI_PANEL_TERRAIN, UI_PANEL_ENGINE}},
    {true, false, 3, {UI_PANEL_PERFORMANCE, UI_PANEL_FRAMES, UI_PANEL_CONTOUR}},
    {true, false, 4, {UI_PANEL_VELOCITIES, UI_PANEL_FORCES, UI_PANEL_DIS, UI_PANEL_SENSORS}},
    {true, true, 1, {UI_PANEL_COEFFICIENTS}},
};

/* Keep panel p inside the window: wholly when it fits, else its title. */
void ui_layout_clamp(ui_app *a, int p)
{
    ui_panel *pn = &a->panel[p];
    const int h = height_of(a, (ui_panel_id)p), bot = bottom(a);
    if (pn->x > a->width - pn->w)
        pn->x = a->width - pn->w;
    if (pn->x < 0)
        pn->x = 0;
    if (pn->y > bot - h)
        pn->y = bot - h;
    if (pn->y < 0)
        pn->y = 0;
}

typedef struct rect {
    int x, y, w, h;
} rect;

static bool rects_meet(const rect *p, const rect *q, int gap)
{
    return p->x < q->x + q->w + gap && q->x < p->x + p->w + gap && p->y < q->y + q->h + gap &&
           q->y < p->y + p->h + gap;
}

static bool free_at(const rect *r, const rect *placed, int n, int gap)
{
    for (int i = 0; i < n; i++)
        if (rects_meet(r, &placed[i], gap))
            return false;
    return true;
}

static long overlap_area(const rect *r, const rect *placed, int n)
{
    long sum = 0;
    for (int i = 0; i < n; i++) {
        const int w = (r->x + r->w < placed[i].x + placed[i].w ? r->x + r->w
                                                              : placed[i].x + placed[i].w) -
                      (r->x > placed[i].x ? r->x : placed[i].x);
        const int h = (r->y + r->h < placed[i].y + placed[i].h ? r->y + r->h
                                                              : placed[i].y + placed[i].h) -
                      (r->y > placed[i].y ? r->y : placed[i].y);
        if (w > 0 && h > 0)
            sum += (long)w * h;
    }
    return sum;
}

/* The free place for r nearest where it is, among the corners the panels
 * already placed and the window's edges give; false when there is none,
 * and r is then where it covers the least of the others. */
static bool free_place(const ui_app *a, rect *r, const rect *placed, int n, int gap)
{
    const int bot = bottom(a);
    int xs[2 * UI_PANEL_COUNT + 2], ys[UI_PANEL_COUNT + 1], nx = 0, ny = 0;
    xs[nx++] = gap;
    xs[nx++] = a->width - gap - r->w;
    ys[ny++] = gap;
    for (int i = 0; i < n; i++) {
        xs[nx++] = placed[i].x + placed[i].w + gap;
        xs[nx++] = placed[i].x - gap - r->w;
        ys[ny++] = placed[i].y + placed[i].h + gap;
    }
    long best = -1, least = -1;
    rect got = *r, covered = *r;
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++) {
            const rect c = {xs[i], ys[j], r->w, r->h};
            if (c.x < 0 || c.x + c.w > a->width || c.y < 0 || c.y + c.h > bot)
                continue;
            const long d = labs((long)(c.x - r->x)) + labs((long)(c.y - r->y));
            if (free_at(&c, placed, n, gap)) {
                if (best < 0 || d < best) {
                    best = d;
                    got = c;
                }
            } else if (best < 0) {
                const long o = overlap_area(&c, placed, n);
                if (least < 0 || o < least) {
                    least = o;
                    covered = c;
                }
            }
        }
    *r = best >= 0 ? got : least >= 0 ? covered : *r;
    return best >= 0;
}

static void resolve_overlaps(ui_app *a)
{
    const int gap = ui_px(a, 6); /* the columns' gap, kept by the panels moved */
    rect placed[UI_PANEL_COUNT];
    int n = 0, left = 0;
    for (int k = 0; k < UI_PANEL_COUNT; k++) {
        const int p = a->zorder[k];
        ui_panel *pn = &a->panel[p];
        if (!pn->visible || pn->moved)
            continue;
        rect r = {pn->x, pn->y, pn->w, height_of(a, (ui_panel_id)p)};
        if (!free_at(&r, placed, n, 0)) {
            left += !free_place(a, &r, placed, n, gap);
            pn->x = r.x;
            pn->y = r.y;
        }
        placed[n++] = r;
    }
    a->layout_overlaps = left;
}

int ui_layout_overlaps(const ui_app *a) { return a->layout_overlaps; }

void ui_layout(ui_app *a)
{
    const int gap = ui_px(a, 6), bot = bottom(a);
    int left_x = gap, right_x = a->width - gap; /* the next column's free edge */
    int prev_first_x = gap, prev_first_w = 0;
    for (size_t g = 0; g < sizeof groups / sizeof groups[0]; g++) {
        const column_group *cg = &groups[g];
        /* This group's column: its width is its widest panel's. */
        int cw = 0;
        for (int i = 0; i < cg->n; i++) {
            const int w = ui_panel_width(a, cg->p[i]);
            cw = w > cw ? w : cw;
        }
        int cx;
        if (cg->overlay)
            cx = cg->right ? prev_first_x + prev_first_w - cw : prev_first_x;
        else
            cx = cg->right ? right_x - cw : left_x;
        prev_first_x = cx;
        prev_first_w = cw;
        int y = gap, col_right = cx + cw, col_left = cx;
        for (int i = 0; i < cg->n; i++) {
            const ui_panel_id id = cg->p[i];
            ui_panel *pn = &a->panel[id];
            const int w = ui_panel_width(a, id), h = height_of(a, id);
            if (y > gap && y + h > bot) {
                /* Does not fit under the one above: a new column further in. */
                if (cg->right) {
                    col_right = col_left - gap;
                    col_left = col_right - cw;
                } else {
                    col_left = col_right + gap;
                    col_right = col_left + cw;
                }
                y = gap;
            }
            pn->w = w;
            if (!pn->moved) {
                pn->x = cg->right ? col_right - w : col_left;
                pn->y = y;
            }
            y += h + gap;
        }
        if (!cg->overlay) {
            if (cg->right)
                right_x = col_left - gap;
            else
                left_x = col_right + gap;
        }
    }
    for (int p = 0; p < UI_PANEL_COUNT; p++)
        ui_layout_clamp(a, p);
    const int before = a->layout_overlaps;
    resolve_overlaps(a);
    if (a->layout_overlaps > 0 && a->layout_overlaps != before)
        snprintf(a->status, sizeof a->status,
                 "%d panel%s over others: the %d x %d window has no free place (hide some, or "
                 "drag them)",
                 a->layout_overlaps, a->layout_overlaps == 1 ? " lies" : "s lie", a->width,
                 a->height);
}

void ui_raise(ui_app *a, int p)
{
    int k = 0;
    while (k < UI_PANEL_COUNT && a->zorder[k] != p)
        k++;
    if (k == UI_PANEL_COUNT)
        return;
    memmove(&a->zorder[k], &a->zorder[k + 1], (size_t)(UI_PANEL_COUNT - 1 - k) * sizeof a->zorder[0]);
    a->zorder[UI_PANEL_COUNT - 1] = p;
}

void ui_show_panel(ui_app *a, int p, bool on)
{
    a->panel[p].visible = on;
    if (on) {
        ui_layout_clamp(a, p);
        ui_raise(a, p);
        /* In front: it is the one that moves to a free place, if any. */
        if (!a->panel[p].moved)
            ui_layout(a);
    }
}

/* A slider row: the label column, the bar, the value column (so that no
 * text is drawn over the bar). */
void ui_slider_span(const ui_app *a, int panel, float *sx, float *sw)
{
    const ui_panel *p = &a->panel[panel];
    const float label = 6.0f * (float)a->line_h, value = 6.5f * (float)a->line_h;
    *sx = (float)p->x + (float)ui_px(a, 6) + label;
    *sw = (float)p->w - label - value - (float)ui_px(a, 18);
    if (*sw < 20)
        *sw = 20;
}

/* Slider position of actuator `key` (DYN_ACT_COUNT: both bow planes) at
 * value v, and back. The rudder's runs the other way: a positive rudder
 * turns the vehicle to port, and starboard is on the right, as the Right
 * arrow key and the game controller's stick have it. */
static double slider_lim(const ui_app *a, int key)
{
    return a->veh.act_max[key == DYN_ACT_COUNT ? DYN_ACT_BOW_PORT : key];
}

double ui_slider_frac_of(const ui_app *a, int key, double v)
{
    const double lim = slider_lim(a, key);
    if (!(lim > 0))
        return 0.5;
    const double f = (v / lim + 1) / 2;
    return key == DYN_ACT_RUDDER ? 1 - f : f;
}

double ui_slider_value_of(const ui_app *a, int key, double frac)
{
    const double f = key == DYN_ACT_RUDDER ? 1 - frac : frac;
    return (f * 2 - 1) * slider_lim(a, key);
}
