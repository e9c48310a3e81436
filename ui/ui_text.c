/* SPDX-License-Identifier: MIT
 * The text panels' shared parts (issue 12): the heading, angle and rudder
 * rules every panel uses (so that 359.96 deg reads 0.0, a level vehicle's
 * roll 0.0 and not -0.0, and a centred rudder has no side everywhere), and the "key\tvalue\n" lines the Mission and
 * Sensors panels are made of: built once, drawn by the render thread,
 * read by the tests, and measured against the panel's width with the
 * renderer's own font. */
#include "ui_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

double ui_heading_deg(double rad)
{
    double d = fmod(rad / DYN_DEG, 360.0);
    if (d < 0)
        d += 360.0;
    /* [0, 360): 359.96 rounds to "360.0", which is 0.0; + 0.0 makes a
     * heading of -0 (north from the west) 0, not "-0.0". */
    return d >= 359.95 ? 0.0 : d + 0.0;
}

const char *ui_signed_deg(double rad, int decimals, char *buf, size_t size)
{
    /* printf keeps the sign of what rounds to zero ("-0.0" for -0.01 deg):
     * a level vehicle reads 0.0, neither +0.0 nor -0.0. */
    snprintf(buf, size, "%+.*f", decimals, rad / DYN_DEG);
    if ((buf[0] == '+' || buf[0] == '-') && strspn(buf + 1, "0.") == strlen(buf + 1))
        memmove(buf, buf + 1, strlen(buf));
    return buf;
}

void ui_rudder_text(double rad, char *buf, size_t size)
{
    /* A positive rudder turns the vehicle to port (heading falls); below
     * the last digit shown there is no side to name. */
    const double d = rad / DYN_DEG;
    if (!(fabs(d) >= 0.05))
        snprintf(buf, size, "0.0 deg");
    else
        snprintf(buf, size, "%.1f deg %s", fabs(d), d > 0 ? "port" : "stbd");
}

void ui_kv_put(char *buf, size_t size, size_t *len, const char *key, const char *fmt, ...)
{
    if (*len + 2 >= size)
        return;
    char val[320];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(val, sizeof val, fmt, ap);
    va_end(ap);
    int k = snprintf(buf + *len, size - *len, "%s\t%s\n", key, val);
    if (k > 0)
        *len += (size_t)k < size - *len ? (size_t)k : size - *len - 1;
}

float ui_kv_key_w(const ui_app *a) { return 5.6f * (float)a->line_h; }

/* The room a value has: the panel's width less the key column and the
 * margins. */
static float value_room(const ui_app *a, float w) { return w - ui_kv_key_w(a) - 12; }

/* The text's head that fits `room` pixels, with "..." when cut. */
static void fit_head(const ren_ctx *r, char *s, float room)
{
    size_t n = strlen(s);
    if (ren_text_width(r, s) <= room)
        return;
    while (n > 3) {
        n--;
        s[n] = '\0';
        char tmp[400];
        snprintf(tmp, sizeof tmp, "%s...", s);
        if (ren_text_width(r, tmp) <= room) {
            snprintf(s + n, 4, "...");
            return;
        }
    }
}

/* Rows drawn in the warning colour: an abort, a phase other than running,
 * a sensor that dropped out or is faulty. */
static bool alarm(const char *key, const char *value)
{
    return (strcmp(key, "Abort") == 0 && strcmp(value, "none") != 0) ||
           (strcmp(key, "Phase") == 0 && strncmp(value, "running", 7) != 0) ||
           strstr(value, "DROPPED") != NULL || strstr(value, "FAULT") != NULL ||
           strstr(value, "no sample") != NULL;
}

void ui_kv_draw(ui_app *a, char *text, float x, float y, float w)
{
    ren_ctx *r = a->ren;
    const int lh = a->line_h;
    const ren_rgba dim = {0.60f, 0.68f, 0.74f, 1}, fg = {0.92f, 0.95f, 0.97f, 1},
                   warn = {1.0f, 0.55f, 0.35f, 1};
    const float kw = ui_kv_key_w(a);
    int i = 0;
    for (char *line = text; *line; i++) {
        char *nl = strchr(line, '\n'), *tab = strchr(line, '\t');
        if (nl)
            *nl = '\0';
        if (tab) {
            *tab = '\0';
            ren_2d_text(r, x + 6, y + (float)(i * lh), line, dim);
            char v[400];
            snprintf(v, sizeof v, "%s", tab + 1);
            fit_head(r, v, value_room(a, w));
            ren_2d_text(r, x + 6 + kw, y + (float)(i * lh), v, alarm(line, tab + 1) ? warn : fg);
        }
        if (!nl)
            break;
        line = nl + 1;
    }
}

int ui_kv_cut(const ui_app *a, const char *text, float w, char *keys, size_t size)
{
    if (size)
        keys[0] = '\0';
    if (!a->ren)
        return -1;
    int cut = 0;
    size_t len = 0;
    for (const char *line = text; *line;) {
        const char *nl = strchr(line, '\n'), *tab = strchr(line, '\t');
        const size_t n = nl ? (size_t)(nl - line) : strlen(line);
        if (tab && tab < line + n) {
            char key[64], v[400];
            snprintf(key, sizeof key, "%.*s", (int)(tab - line), line);
            snprintf(v, sizeof v, "%.*s", (int)(line + n - tab - 1), tab + 1);
            if (ren_text_width(a->ren, v) > value_room(a, w)) {
                const int k = snprintf(keys + len, size - len, "%s%s", cut ? "," : "", key);
                if (k > 0 && (size_t)k < size - len)
                    len += (size_t)k;
                cut++;
            }
        }
        if (!nl)
            break;
        line = nl + 1;
    }
    return cut;
}

int ui_panel_cut_rows(const ui_app *a, ui_panel_id p, char *keys, size_t size)
{
    char text[4096];
    if (p == UI_PANEL_MISSION)
        ui_mission_panel_text(a, text, sizeof text);
    else if (p == UI_PANEL_SENSORS)
        ui_sensors_panel_text(a, text, sizeof text);
    else
        return -1;
    return ui_kv_cut(a, text, (float)ui_panel_width(a, p), keys, size);
}
