/* SPDX-License-Identifier: MIT
 * Faults from the keyboard (issue 12): F arms the fault keys, a digit
 * strikes one (docs/pilot.md, "Faults"). A fault goes to the sim as an
 * ENG_CMD_FAULT, which holds the actuator from the next step and writes
 * the tape's fault line when recording, so that a replay of the tape
 * strikes it at the same step. The faults in force come back with every
 * snapshot and are shown above the status bar.
 *
 * A sensor fault (with a mission) goes to the autopilot and, as an
 * ENG_CMD_SENSOR_FAULT, to the sim, which applies nothing but carries it
 * in its snapshots, onto a tape started later (its line at 0) and onto the
 * tape being recorded (its line now). A replay shows the tape's
 * sensor_fault lines as it reaches them, on the status line and in the
 * faults panel, and applies none: the autopilot's answer is in the
 * tape's commands.
 *
 * Main thread for the keys, render thread for the drawing; both with the
 * app's lock held (ui_handle_event, ui_panels_draw). */
#include "ui_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The digit keys, in dyn_fault_kind order (1: rudder_jam ... 8: prop_limit). */
static const char *const labels[DYN_FAULT_KIND_COUNT] = {
    "rudder jammed where it is", "stern planes jammed where they are",
    "bow planes jammed where they are", "rudder lost", "stern planes lost", "bow planes lost",
    "propeller lost", "propeller limited to 50%",
};

#define KEY_PROP_LIMIT 0.5 /* fraction of RPM_MAX the 8 key leaves */

/* The fin a jam holds where it is: its position now, to 0.1 deg (a value
 * that the tape's decimal degrees carry exactly). */
static double jam_angle(const ui_app *a, int kind)
{
    const int act = kind == DYN_FAULT_RUDDER_JAM  ? DYN_ACT_RUDDER
                    : kind == DYN_FAULT_STERN_JAM ? DYN_ACT_STERN
                                                  : DYN_ACT_BOW_PORT;
    const double deg = round(a->snap.state.act[act] / DYN_DEG * 10) / 10;
    return deg * DYN_DEG;
}

/* With a mission: the sensor faults, by letter (the autopilot's sensors;
 * the tape carries what the autopilot then commanded, and a sensor_fault
 * line saying what struck). */
static const struct {
    int key, kind;
    const char *label;
} sensor_keys[] = {
    {'d', GNC_FAULT_DEPTH_DROPOUT, "no pressure depth"},
    {'c', GNC_FAULT_COMPASS_DROPOUT, "no compass"},
    {'a', GNC_FAULT_ALTIMETER_DROPOUT, "no altimeter"},
    {'s', GNC_FAULT_SONAR_DROPOUT, "no sonar returns"},
};
enum { SENSOR_KEYS = sizeof sensor_keys / sizeof sensor_keys[0] };

static void strike_sensor(ui_app *a, int kind)
{
    const char *name = gnc_fault_kind_name((gnc_fault_kind)kind);
    if (!a->mission) {
        snprintf(a->status, sizeof a->status,
                 "fault %s: the sensors are a mission's (pilot --mission F)", name);
        return;
    }
    if (!ui_mission_strike_fault(a, kind, 0)) {
        snprintf(a->status, sizeof a->status, "command queue full: fault %s not struck", name);
        return;
    }
    /* The sim's record of it: in its snapshots (the faults panel), and on
     * the tape as a sensor_fault line, now or at the start of a tape begun
     * later, which a replay reports (the autopilot's answer is in the
     * commands that follow). */
    const eng_cmd c = {ENG_CMD_SENSOR_FAULT, kind - DYN_FAULT_KIND_COUNT, 0, -1.0};
    const bool noted = a->sim && eng_sim_command(a->sim, &c);
    snprintf(a->status, sizeof a->status, "fault %s: told to the autopilot%s", name,
             noted ? (a->recording ? " (on the tape as a sensor_fault line)" : "")
             : a->recording ? " (the tape's queue was full: no sensor_fault line)"
                            : " (the sim's queue was full: not in the faults panel nor on a "
                              "tape recorded later)");
}

void ui_faults_strike(ui_app *a, int kind)
{
    if (kind < 0 || kind >= DYN_FAULT_KIND_COUNT)
        return;
    const int takes = dyn_fault_kind_takes(kind);
    const double value = takes == DYN_FAULT_TAKES_ANGLE      ? jam_angle(a, kind)
                         : takes == DYN_FAULT_TAKES_FRACTION ? KEY_PROP_LIMIT
                                                             : 0;
    const eng_cmd c = {ENG_CMD_FAULT, kind, value, -1.0};
    if (!a->sim || !eng_sim_command(a->sim, &c)) {
        snprintf(a->status, sizeof a->status, "command queue full: fault %s not struck",
                 dyn_fault_kind_name(kind));
        return;
    }
    a->commands_sent++;
    /* The fin and propeller kinds are the mission's first eight: the
     * autopilot is told too, and reacts as to a mission's fault item. */
    const bool told = a->mission && ui_mission_strike_fault(a, kind, value);
    char what[64] = "";
    if (takes == DYN_FAULT_TAKES_ANGLE)
        snprintf(what, sizeof what, " at %.1f deg", value / DYN_DEG);
    snprintf(a->status, sizeof a->status, "fault %s%s%s%s", dyn_fault_kind_name(kind), what,
             a->recording ? " (on the tape)" : "",
             told ? ", told to the autopilot" : a->mission ? ", the autopilot not told (queue full)" : "");
}

bool ui_faults_key(ui_app *a, int k)
{
    if (!a->fault_armed) {
        if (k != 'f')
            return false;
        a->fault_armed = true;
        snprintf(a->status, sizeof a->status, "fault keys: 1..8%s strike one (see the list), Esc "
                 "cancels", a->mission ? ", D C A S" : "");
        return true;
    }
    a->fault_armed = false;
    if (k >= '1' && k < '1' + DYN_FAULT_KIND_COUNT) {
        ui_faults_strike(a, k - '1');
        return true;
    }
    for (int i = 0; i < SENSOR_KEYS; i++)
        if (k == sensor_keys[i].key) {
            strike_sensor(a, sensor_keys[i].kind);
            return true;
        }
    snprintf(a->status, sizeof a->status, "no fault struck");
    /* Esc and F only cancel; any other key does what it does. */
    return k == UI_KEY_ESCAPE || k == 'f';
}

/* The faults panel's line i (0: the actuators', 1: the sensors'), or false
 * when it has nothing to show. */
static bool faults_line(const ui_app *a, int i, char *line, size_t size)
{
    char buf[300];
    if (i == 0) {
        if (!a->snap.faults.struck || dyn_faults_describe(&a->snap.faults, buf, sizeof buf) == 0)
            return false;
        snprintf(line, size, "FAULTS  %s", buf);
        return true;
    }
    const dyn_sensor_faults *sf = &a->snap.sensor_faults;
    if (!sf->struck || dyn_sensor_faults_describe(sf, buf, sizeof buf) == 0)
        return false;
    /* A replay's are the recorded flight's: shown, never applied. */
    snprintf(line, size, "SENSOR FAULTS  %s%s", buf,
             a->playing ? "  (recorded, not applied)" : "");
    return true;
}

void ui_faults_text(const ui_app *a, char *buf, size_t size)
{
    size_t len = 0;
    if (size)
        buf[0] = '\0';
    for (int i = 0; i < 2 && len + 1 < size; i++) {
        char line[400];
        if (!faults_line(a, i, line, sizeof line))
            continue;
        const int n = snprintf(buf + len, size - len, "%s\n", line);
        if (n < 0)
            break;
        len += (size_t)n < size - len ? (size_t)n : size - len - 1;
    }
}

void ui_faults_note(ui_app *a)
{
    const dyn_sensor_faults *sf = &a->snap.sensor_faults;
    const unsigned fresh = sf->struck & ~a->sensor_seen;
    a->sensor_seen = sf->struck;
    if (!fresh || !a->playing)
        return; /* a key's was said when it was struck */
    int k = 0;
    while (!(fresh & (1u << k)))
        k++;
    /* The tape's line that struck it: the last of its kind reached. */
    const dyn_tape_sensor_fault *line = NULL;
    for (int i = 0; a->have_tape && i < a->tape.sensor_fault_count; i++) {
        const dyn_tape_sensor_fault *f = &a->tape.sensor_faults[i];
        if (f->t > a->snap.t + 1e-6 * a->def_dt)
            break;
        if (f->kind == k)
            line = f;
    }
    if (line)
        snprintf(a->status, sizeof a->status,
                 "tape line %d: sensor fault %s at %g s of the recorded flight (shown, not applied)",
                 line->line, dyn_sensor_fault_name(k), line->t);
    else
        snprintf(a->status, sizeof a->status,
                 "tape: sensor fault %s by %.2f s of the recorded flight (shown, not applied)",
                 dyn_sensor_fault_name(k), a->snap.t);
}

void ui_faults_draw(ui_app *a)
{
    ren_ctx *r = a->ren;
    const ren_rgba bg = {0.25f, 0.03f, 0.03f, 1.0f}, fg = {1.0f, 0.78f, 0.74f, 1},
                   head = {1.0f, 0.45f, 0.38f, 1};
    const float lh = (float)a->line_h;
    float y = (float)(a->height - ui_status_h(a)) - lh - 4;
    char buf[300];
    for (int i = 0; i < 2; i++) { /* the actuators' lowest, as before */
        char line[400];
        if (!faults_line(a, i, line, sizeof line))
            continue;
        const float w = ren_text_width(r, line) + 12;
        ren_2d_rect(r, 0, y, w, lh + 4, bg);
        ren_2d_text(r, 6, y + 2, line, fg);
        y -= lh + 4;
    }
    if (!a->fault_armed)
        return;
    /* The fault keys, above the faults in force. */
    const int rows = DYN_FAULT_KIND_COUNT + (a->mission ? SENSOR_KEYS : 0);
    const float h = (float)(rows + 1) * lh + 10;
    float w = 0;
    for (int k = 0; k < DYN_FAULT_KIND_COUNT; k++) {
        snprintf(buf, sizeof buf, "%d  %-11s %s", k + 1, dyn_fault_kind_name(k), labels[k]);
        const float tw = ren_text_width(r, buf);
        w = tw > w ? tw : w;
    }
    w += 16;
    y -= h;
    ren_2d_rect(r, 0, y, w, h, bg);
    ren_2d_frame(r, 0, y, w, h, 1, head);
    ren_2d_text(r, 8, y + 4, "Fault keys (Esc cancels)", head);
    for (int k = 0; k < DYN_FAULT_KIND_COUNT; k++) {
        snprintf(buf, sizeof buf, "%d  %-11s %s", k + 1, dyn_fault_kind_name(k), labels[k]);
        ren_2d_text(r, 8, y + 4 + (float)(k + 1) * lh, buf, fg);
    }
    for (int i = 0; a->mission && i < SENSOR_KEYS; i++) {
        snprintf(buf, sizeof buf, "%c  %s: %s", sensor_keys[i].key - 32,
                 gnc_fault_kind_name((gnc_fault_kind)sensor_keys[i].kind), sensor_keys[i].label);
        ren_2d_text(r, 8, y + 4 + (float)(DYN_FAULT_KIND_COUNT + 1 + i) * lh, buf, fg);
    }
}
