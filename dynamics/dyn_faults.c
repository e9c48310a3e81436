/* SPDX-License-Identifier: MIT
 * Actuator faults (issue 12): a fin jammed at an angle or lost, the
 * propeller lost or limited, struck by a tape's fault line or a key in the
 * window (docs/tapes.md, "Faults"). They act on the commands, after
 * whatever issued them, so a fault struck at the same step of the same
 * commands gives the same run bit for bit.
 *
 * The names are the mission's fin and propeller fault kinds too
 * (gnc_fault_kind's first eight, docs/interfaces.md): this table is their
 * one source, which gnc reads (gnc may use dynamics, never the reverse).
 * A mission's faults also tell its autopilot, which reacts; these are the
 * actuators alone, for tapes, the library and manual piloting. */
#include "dyn.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const kind_names[DYN_FAULT_KIND_COUNT] = {
    "rudder_jam", "stern_jam", "bow_jam", "rudder_lost",
    "stern_lost", "bow_lost",  "prop_lost", "prop_limit",
};

static const char *const sensor_names[DYN_SENSOR_FAULT_COUNT] = {
    "depth_dropout", "depth_drift",       "compass_dropout",
    "compass_drift", "altimeter_dropout", "sonar_dropout",
};

const char *dyn_sensor_fault_name(int i)
{
    return i >= 0 && i < DYN_SENSOR_FAULT_COUNT ? sensor_names[i] : "?";
}

int dyn_sensor_fault_find(const char *name)
{
    for (int i = 0; i < DYN_SENSOR_FAULT_COUNT; i++)
        if (strcmp(name, sensor_names[i]) == 0)
            return i;
    return DYN_SENSOR_FAULT_COUNT;
}

int dyn_sensor_fault_takes_rate(int i) { return i == 1 || i == 3; }

const char *dyn_fault_kind_name(int kind)
{
    return kind >= 0 && kind < DYN_FAULT_KIND_COUNT ? kind_names[kind] : "?";
}

int dyn_fault_kind_find(const char *name)
{
    for (int k = 0; k < DYN_FAULT_KIND_COUNT; k++)
        if (strcmp(name, kind_names[k]) == 0)
            return k;
    return DYN_FAULT_KIND_COUNT;
}

int dyn_fault_kind_takes(int kind)
{
    if (kind == DYN_FAULT_RUDDER_JAM || kind == DYN_FAULT_STERN_JAM || kind == DYN_FAULT_BOW_JAM)
        return DYN_FAULT_TAKES_ANGLE;
    if (kind == DYN_FAULT_PROP_LIMIT)
        return DYN_FAULT_TAKES_FRACTION;
    return DYN_FAULT_TAKES_NOTHING;
}

void dyn_faults_init(dyn_faults *f)
{
    memset(f, 0, sizeof *f);
    f->rpm_fraction = 1;
}

/* The fin (or fins) a fin fault holds. */
static unsigned fins_of(int kind)
{
    switch (kind) {
    case DYN_FAULT_RUDDER_JAM:
    case DYN_FAULT_RUDDER_LOST: return 1u << DYN_ACT_RUDDER;
    case DYN_FAULT_STERN_JAM:
    case DYN_FAULT_STERN_LOST: return 1u << DYN_ACT_STERN;
    case DYN_FAULT_BOW_JAM:
    case DYN_FAULT_BOW_LOST: return 1u << DYN_ACT_BOW_PORT | 1u << DYN_ACT_BOW_STBD;
    default: return 0;
    }
}

int dyn_faults_strike(dyn_faults *f, int kind, double value)
{
    if (kind < 0 || kind >= DYN_FAULT_KIND_COUNT)
        return -1;
    f->struck |= 1u << kind;
    f->count++;
    const unsigned fins = fins_of(kind);
    /* A lost fin gives no force: as a fin held at 0 (as gnc_factors.c). A
     * later fault on the same fin replaces the earlier one. */
    const double angle = dyn_fault_kind_takes(kind) == DYN_FAULT_TAKES_ANGLE ? value : 0;
    for (int a = 0; a < DYN_ACT_RPM; a++)
        if (fins & (1u << a)) {
            f->held |= 1u << a;
            f->hold[a] = angle;
        }
    if (kind == DYN_FAULT_PROP_LOST)
        f->rpm_fraction = 0;
    if (kind == DYN_FAULT_PROP_LIMIT && value < f->rpm_fraction)
        f->rpm_fraction = value;
    return 0;
}

void dyn_faults_apply(const dyn_faults *f, const dyn_vehicle *v, dyn_command *cmd)
{
    if (!f->struck)
        return;
    for (int a = 0; a < DYN_ACT_RPM; a++) {
        if (!(f->held & (1u << a)))
            continue;
        const double lim = v->act_max[a];
        const double h = f->hold[a];
        cmd->act[a] = h > lim ? lim : h < -lim ? -lim : h;
    }
    const double rpm = f->rpm_fraction * v->act_max[DYN_ACT_RPM];
    if (cmd->act[DYN_ACT_RPM] > rpm)
        cmd->act[DYN_ACT_RPM] = rpm;
    if (cmd->act[DYN_ACT_RPM] < -rpm)
        cmd->act[DYN_ACT_RPM] = -rpm;
}

size_t dyn_fault_kind_list(char *buf, size_t size)
{
    size_t len = 0;
    if (size)
        buf[0] = '\0';
    for (int k = 0; k < DYN_FAULT_KIND_COUNT && size; k++) {
        const int n = snprintf(buf + len, size - len, "%s%s", k ? " " : "", kind_names[k]);
        if (n < 0 || (size_t)n >= size - len)
            break;
        len += (size_t)n;
    }
    return len;
}

size_t dyn_faults_describe(const dyn_faults *f, char *buf, size_t size)
{
    size_t len = 0;
    if (size)
        buf[0] = '\0';
    for (int k = 0; k < DYN_FAULT_KIND_COUNT && size; k++) {
        if (!(f->struck & (1u << k)))
            continue;
        char item[64];
        const int takes = dyn_fault_kind_takes(k);
        const unsigned fins = fins_of(k);
        int a = 0;
        while (fins && !(fins & (1u << a)))
            a++;
        if (takes == DYN_FAULT_TAKES_ANGLE)
            snprintf(item, sizeof item, "%s %.0f deg", kind_names[k], f->hold[a] / DYN_DEG);
        else if (takes == DYN_FAULT_TAKES_FRACTION)
            snprintf(item, sizeof item, "%s %.0f%%", kind_names[k], f->rpm_fraction * 100);
        else
            snprintf(item, sizeof item, "%s", kind_names[k]);
        const int n = snprintf(buf + len, size - len, "%s%s", len ? ", " : "", item);
        if (n < 0 || (size_t)n >= size - len)
            break;
        len += (size_t)n;
    }
    return len;
}

int dyn_sensor_faults_strike(dyn_sensor_faults *f, int kind, double rate)
{
    if (kind < 0 || kind >= DYN_SENSOR_FAULT_COUNT || !isfinite(rate))
        return -1;
    f->struck |= 1u << kind;
    f->rate[kind] = dyn_sensor_fault_takes_rate(kind) ? rate : 0;
    return 0;
}

size_t dyn_sensor_faults_describe(const dyn_sensor_faults *f, char *buf, size_t size)
{
    size_t len = 0;
    if (size)
        buf[0] = '\0';
    for (int k = 0; k < DYN_SENSOR_FAULT_COUNT && size; k++) {
        if (!(f->struck & (1u << k)))
            continue;
        char item[64];
        if (!dyn_sensor_fault_takes_rate(k))
            snprintf(item, sizeof item, "%s", sensor_names[k]);
        else if (strcmp(sensor_names[k], "compass_drift") == 0)
            snprintf(item, sizeof item, "%s %g deg/s", sensor_names[k], f->rate[k] / DYN_DEG);
        else
            snprintf(item, sizeof item, "%s %g m/s", sensor_names[k], f->rate[k]);
        const int n = snprintf(buf + len, size - len, "%s%s", len ? ", " : "", item);
        if (n < 0 || (size_t)n >= size - len)
            break;
        len += (size_t)n;
    }
    return len;
}
