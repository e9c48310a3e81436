/* SPDX-License-Identifier: MIT
 * The Sensors panel (issue 12; key S, `--panels sensors`): each of the
 * mission's sensors as the pilot last read it (gnc_pilot.meas, after the
 * faults in force were applied), how old that reading is, and what is
 * wrong with it: a sensor that stopped giving samples (random dropouts in
 * a row, or a dropout fault) says so, as does a drifting one. Shown units
 * follow the other panels (feet and knots beside metres and m/s, degrees);
 * everything underneath is SI. The values are the report's that the
 * dynamics thread wrote into the snapshot drawn. */
#include "ui_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define FT_PER_M 3.28083989501312
#define KN_PER_MS (3600.0 / 1852.0)
#define SENSOR_ROWS 12

/* How long since sensor id gave a good sample, s (INFINITY: never). The
 * perfect models read depth, attitude and rates exactly at every update. */
static double age_of(const ui_mission_report *r, gnc_sensor_id id)
{
    const gnc_pilot *p = &r->pilot;
    if (p->sensors.cfg.perfect && id <= GNC_SENSOR_GYRO)
        return p->updates > 0 ? 0 : INFINITY;
    return r->sensor_good_t[id] < 0 ? INFINITY : p->meas.t - r->sensor_good_t[id];
}

/* "": the last sample is as recent as the sensor's rate gives (two periods
 * and a half of grace: one random dropout is normal), else why not. */
static void staleness(const ui_mission_report *r, gnc_sensor_id id, char *buf, size_t size)
{
    const double rate = r->pilot.sensors.cfg.m[id].rate, age = age_of(r, id);
    buf[0] = '\0';
    if (!isfinite(age))
        snprintf(buf, size, "no sample yet");
    else if (rate > 0 && age > 2.5 / rate)
        snprintf(buf, size, "no sample for %.1f s", age);
}

static void depth_row(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_pilot *p = &r->pilot;
    const double d = p->meas.depth;
    char st[64];
    staleness(r, GNC_SENSOR_DEPTH, st, sizeof st);
    if (p->fx.sensor.dropout & GNC_DROP_DEPTH)
        ui_kv_put(buf, size, len, "Depth", "DROPPED: %.1f m dead-reckoned", d);
    else if (st[0])
        ui_kv_put(buf, size, len, "Depth", "%s (%.2f m held)", st, d);
    else if (p->fx.sensor.depth_bias != 0)
        ui_kv_put(buf, size, len, "Depth", "%.2f m, FAULT drift %+.2f m", d,
                  p->fx.sensor.depth_bias);
    else
        ui_kv_put(buf, size, len, "Depth", "%.2f m (%.1f ft)", d, d * FT_PER_M);
}

static void heading_row(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_pilot *p = &r->pilot;
    const double h = ui_heading_deg(p->meas.psi);
    char st[64], drift[32];
    staleness(r, GNC_SENSOR_COMPASS, st, sizeof st);
    if (p->fx.sensor.dropout & GNC_DROP_COMPASS)
        ui_kv_put(buf, size, len, "Heading", "DROPPED: %.1f deg from the gyros", h);
    else if (st[0])
        ui_kv_put(buf, size, len, "Heading", "%s (%.1f deg held)", st, h);
    else if (p->fx.sensor.heading_bias != 0)
        ui_kv_put(buf, size, len, "Heading", "%.1f deg, FAULT drift %s deg", h,
                  ui_signed_deg(p->fx.sensor.heading_bias, 1, drift, sizeof drift));
    else
        ui_kv_put(buf, size, len, "Heading", "%.1f deg", h);
}

static void dvl_rows(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_pilot *p = &r->pilot;
    const gnc_meas *m = &p->meas;
    char st[64];
    staleness(r, GNC_SENSOR_DVL, st, sizeof st);
    int beams = 0;
    for (int b = 0; b < 4; b++)
        beams += m->dvl_beam[b] > 0;
    const double range = p->sensors.cfg.m[GNC_SENSOR_DVL].range;
    if (st[0])
        ui_kv_put(buf, size, len, "DVL lock", "none: %s", st);
    else if (m->dvl_bottom)
        ui_kv_put(buf, size, len, "DVL lock", "bottom (%d of 4 beams)", beams);
    else
        ui_kv_put(buf, size, len, "DVL lock", "water (no floor within %.0f m)", range);
    /* Over the ground with bottom lock, through the water without. */
    const double *v = m->dvl_bottom ? m->dvl_ground : m->dvl_water;
    ui_kv_put(buf, size, len, m->dvl_bottom ? "DVL ground" : "DVL water",
              "%.2f kn, u v w %+.2f %+.2f %+.2f", hypot(v[0], v[1]) * KN_PER_MS, v[0], v[1],
              v[2]);
}

static void altitude_row(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_pilot *p = &r->pilot;
    const gnc_meas *m = &p->meas;
    char st[64];
    staleness(r, GNC_SENSOR_ALTIMETER, st, sizeof st);
    if (p->fx.sensor.dropout & GNC_DROP_ALTIMETER)
        ui_kv_put(buf, size, len, "Altitude", "DROPPED (fault): no altitude");
    else if (st[0])
        ui_kv_put(buf, size, len, "Altitude", "%s", st);
    else if (m->has_altitude)
        ui_kv_put(buf, size, len, "Altitude", "%.1f m (%.1f ft)", m->altitude,
                  m->altitude * FT_PER_M);
    else
        ui_kv_put(buf, size, len, "Altitude", "no floor within %.0f m",
                  p->sensors.cfg.m[GNC_SENSOR_ALTIMETER].range);
}

static void gps_row(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_meas *m = &r->pilot.meas;
    char st[64];
    staleness(r, GNC_SENSOR_GPS, st, sizeof st);
    if (!m->gps_valid)
        ui_kv_put(buf, size, len, "GPS", "no fix (submerged, %.1f m)", m->depth);
    else if (st[0])
        ui_kv_put(buf, size, len, "GPS", "no fix: %s", st);
    else
        ui_kv_put(buf, size, len, "GPS", "fix N %.1f E %.1f m", m->gps[0], m->gps[1]);
}

static void sonar_rows(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    const gnc_pilot *p = &r->pilot;
    const gnc_sonar *so = &p->fx.sonar;
    if (!p->m->fx.sonar.enabled) {
        ui_kv_put(buf, size, len, "Sonar", "off (no sonar item)");
        ui_kv_put(buf, size, len, "Nearest", "-");
        return;
    }
    if (p->fx.sensor.dropout & GNC_DROP_SONAR) {
        ui_kv_put(buf, size, len, "Sonar", "DROPPED (fault): no returns");
        ui_kv_put(buf, size, len, "Nearest", "-");
        return;
    }
    int hits = 0;
    for (int i = 0; i < so->count && i < GNC_SONAR_MAX_BEAMS; i++)
        hits += so->r[i].hit != 0;
    if (so->scans == 0)
        ui_kv_put(buf, size, len, "Sonar", "no scan yet");
    else
        ui_kv_put(buf, size, len, "Sonar", "%d contact%s, %d beams", hits, hits == 1 ? "" : "s",
                  so->count);
    if (so->nearest >= 0 && so->nearest < so->count && so->nearest < GNC_SONAR_MAX_BEAMS) {
        const gnc_sonar_return *n = &so->r[so->nearest];
        const double b = n->bearing / DYN_DEG;
        char elev[32];
        ui_kv_put(buf, size, len, "Nearest", "%.1f m, %.0f deg %s, elev %s", n->range, fabs(b),
                  b > 0.5 ? "stbd" : b < -0.5 ? "port" : "ahead",
                  ui_signed_deg(n->elevation, 0, elev, sizeof elev));
    } else {
        ui_kv_put(buf, size, len, "Nearest", "none within %.0f m", so->cfg.range);
    }
}

/* The share of samples lost to random dropouts so far, per sensor whose
 * model has them. */
static void dropped_row(char *buf, size_t size, size_t *len, const ui_mission_report *r)
{
    static const char *const shortname[GNC_SENSOR_COUNT] = {"depth", "compass", "att", "gyro",
                                                            "dvl", "alt", "gps"};
    const gnc_sensors *z = &r->pilot.sensors;
    char v[200] = "";
    size_t n = 0;
    for (int i = 0; i < GNC_SENSOR_COUNT; i++) {
        if (!(z->cfg.m[i].dropout > 0) || z->s[i].samples == 0)
            continue;
        const int k = snprintf(v + n, sizeof v - n, "%s%s %.1f%%", n ? " " : "", shortname[i],
                               100.0 * (double)z->s[i].dropped / (double)z->s[i].samples);
        if (k > 0 && (size_t)k < sizeof v - n)
            n += (size_t)k;
    }
    ui_kv_put(buf, size, len, "Dropped", "%s", n ? v : "none");
}

void ui_sensors_panel_text(const ui_app *a, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    const ui_mission_report *r = ui_mission_view(a);
    if (!r) {
        ui_kv_put(buf, size, &len, "Sensors", "a mission's (pilot --mission F)");
        return;
    }
    const gnc_pilot *p = &r->pilot;
    const gnc_meas *m = &p->meas;
    if (p->sensors.cfg.perfect)
        ui_kv_put(buf, size, &len, "Models", "perfect (exact), t %.1f s", m->t);
    else
        ui_kv_put(buf, size, &len, "Models", "noisy (seeded), t %.1f s", m->t);
    depth_row(buf, size, &len, r);
    heading_row(buf, size, &len, r);
    char a0[32], a1[32], a2[32];
    ui_kv_put(buf, size, &len, "Roll, pitch", "%s, %s deg", ui_signed_deg(m->phi, 1, a0, sizeof a0),
              ui_signed_deg(m->theta, 1, a1, sizeof a1));
    ui_kv_put(buf, size, &len, "Rates p q r", "%s %s %s deg/s",
              ui_signed_deg(m->nu[3], 2, a0, sizeof a0), ui_signed_deg(m->nu[4], 2, a1, sizeof a1),
              ui_signed_deg(m->nu[5], 2, a2, sizeof a2));
    dvl_rows(buf, size, &len, r);
    altitude_row(buf, size, &len, r);
    gps_row(buf, size, &len, r);
    sonar_rows(buf, size, &len, r);
    dropped_row(buf, size, &len, r);
}

int ui_sensors_panel_content_h(const ui_app *a)
{
    return (a->mission ? SENSOR_ROWS : 1) * a->line_h + 6;
}

void ui_sensors_panel_draw(ui_app *a, float x, float y, float w)
{
    static char text[4096]; /* render thread, lock held */
    ui_sensors_panel_text(a, text, sizeof text);
    ui_kv_draw(a, text, x, y, w);
}
