/* SPDX-License-Identifier: MIT
 * The mission items of issue 12's navigation half (docs/interfaces.md,
 * section Missions): `sensors`, `sensor`, `navigation MODE key=...` and the
 * changing current's `current_at`, `current_depth`, `current_tide`,
 * `current_jet`. gnc_mission.c hands every line whose item it does not know
 * here; each error is "file:line: message". */
#include "gnc.h"
#include "gnc_kv.h"
#include "fio.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct nctx {
    const char *path;
    int line;
    gnc_error *err;
} nctx;

static int nfail(const nctx *c, const char *fmt, ...)
{
    char buf[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char raw[sizeof c->err->msg];
    snprintf(raw, sizeof raw, "%s:%d: %s", c->path, c->line, buf);
    fio_escape(c->err->msg, sizeof c->err->msg, raw); /* words quoted from the file: one line */
    return -1;
}

/* key=value words from index `from` (gnc_kv.h). */
static int pairs(const nctx *c, const char *item, int n, char **keys, char **vals, int from,
                 gnc_kv *kv, int nk)
{
    char msg[400];
    if (gnc_kv_take(item, n, keys, vals, from, kv, nk, msg, sizeof msg) != 0)
        return nfail(c, "%s", msg);
    return 0;
}

static int required(const nctx *c, const char *item, gnc_kv *kv, int nk, const char *key)
{
    char msg[400];
    if (gnc_kv_need(item, kv, nk, key, msg, sizeof msg) != 0)
        return nfail(c, "%s", msg);
    return 0;
}

static int known_flag(const nctx *c, const char *item, gnc_kv *kv, int nk, int *out)
{
    gnc_kv *k = gnc_kv_get(kv, nk, "known");
    *out = 0;
    if (!k->have)
        return 0;
    if (k->num != 0 && k->num != 1)
        return nfail(c, "%s: known=%g: use 0 or 1", item, k->num);
    *out = k->num == 1;
    return 0;
}

/* ------------------------------------------------------------------------
 * sensors, sensor
 * ---------------------------------------------------------------------- */

static int item_sensors(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    if (n != 2 || vals[1])
        return nfail(c, "sensors: expected 'sensors perfect' or 'sensors noisy'");
    if (m->sensors_line)
        return nfail(c, "sensors: given twice (first on line %d)", m->sensors_line);
    if (strcmp(keys[1], "perfect") == 0)
        m->sensors.perfect = 1;
    else if (strcmp(keys[1], "noisy") == 0)
        m->sensors.perfect = 0;
    else
        return nfail(c, "sensors: '%s': use perfect or noisy", keys[1]);
    m->sensors_line = c->line;
    return 1;
}

/* Angles in the file are degrees (deg, deg/s, deg/sqrt(s)), the rest SI. */
static int item_sensor(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    if (n < 2 || vals[1])
        return nfail(c, "sensor: expected 'sensor NAME key=value ...' (depth compass attitude "
                        "gyro dvl altimeter gps)");
    const gnc_sensor_id id = gnc_sensor_find(keys[1]);
    if (id == GNC_SENSOR_COUNT)
        return nfail(c, "sensor: unknown sensor '%s' (depth compass attitude gyro dvl "
                        "altimeter gps)",
                     keys[1]);
    gnc_kv kv[] = {{"bias", 0, 0, 0, 0},    {"white", 0, 0, 0, 0}, {"walk", 0, 0, 0, 0},
                   {"dropout", 0, 0, 0, 0}, {"rate", 0, 0, 0, 0},  {"range", 0, 0, 0, 0},
                   {"scale", 0, 0, 0, 0},   {"water", 0, 0, 0, 0}};
    const int nk = 8;
    char item[40];
    snprintf(item, sizeof item, "sensor %s", keys[1]);
    if (pairs(c, item, n, keys, vals, 2, kv, nk) != 0)
        return -1;
    if (n == 2)
        return nfail(c, "%s: name at least one of bias= white= walk= dropout= rate= range= "
                        "scale= water=",
                     item);
    const int ranged = id == GNC_SENSOR_DVL || id == GNC_SENSOR_ALTIMETER || id == GNC_SENSOR_GPS;
    if (kv[5].have && !ranged)
        return nfail(c, "%s: range= is for dvl, altimeter and gps", item);
    if (kv[6].have && id != GNC_SENSOR_DVL && id != GNC_SENSOR_ALTIMETER)
        return nfail(c, "%s: scale= is for dvl and altimeter", item);
    if (kv[7].have && id != GNC_SENSOR_DVL)
        return nfail(c, "%s: water= is for the dvl", item);
    for (int i = 0; i < nk; i++)
        if (kv[i].have && kv[i].num < 0)
            return nfail(c, "%s: %s=%g must not be negative", item, kv[i].key, kv[i].num);
    if (kv[3].have && !(kv[3].num < 1))
        return nfail(c, "%s: dropout=%g: a probability below 1", item, kv[3].num);
    if (kv[4].have && !(kv[4].num > 0 && kv[4].num <= 1000))
        return nfail(c, "%s: rate=%g Hz: use more than 0, at most 1000", item, kv[4].num);
    if (kv[5].have && !(kv[5].num > 0))
        return nfail(c, "%s: range=%g must be positive", item, kv[5].num);
    const int angular = id == GNC_SENSOR_COMPASS || id == GNC_SENSOR_ATTITUDE ||
                        id == GNC_SENSOR_GYRO;
    const double u = angular ? DYN_DEG : 1.0;
    gnc_noise_model *nm = &m->sensors.m[id];
    if (kv[0].have)
        nm->bias = kv[0].num * u;
    if (kv[1].have)
        nm->white = kv[1].num * u;
    if (kv[2].have)
        nm->walk = kv[2].num * u;
    if (kv[3].have)
        nm->dropout = kv[3].num;
    if (kv[4].have)
        nm->rate = kv[4].num;
    if (kv[5].have)
        nm->range = kv[5].num;
    if (kv[6].have)
        nm->scale = kv[6].num;
    if (kv[7].have)
        nm->water = kv[7].num;
    if (!m->sensor_lines)
        m->sensor_lines = c->line;
    return 1;
}

/* ------------------------------------------------------------------------
 * navigation MODE [keys]
 * ---------------------------------------------------------------------- */

static int item_navigation(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    if (n < 2 || vals[1])
        return nfail(c, "navigation: expected 'navigation MODE [key=value ...]' (MODE "
                        "dead-reckoning, truth, dvl or tan)");
    const gnc_nav_mode mode = gnc_nav_mode_find(keys[1]);
    if (mode == GNC_NAV_COUNT)
        return nfail(c, "navigation: '%s': use dead-reckoning, truth, dvl or tan", keys[1]);
    gnc_kv kv[] = {{"current_sigma", 0, 0, 0, 0}, {"current_walk", 0, 0, 0, 0},
                   {"init_sigma", 0, 0, 0, 0},    {"particles", 0, 0, 0, 0},
                   {"interval", 0, 0, 0, 0},      {"map_sigma", 0, 0, 0, 0},
                   {"init_dx", 0, 0, 0, 0},       {"init_dy", 0, 0, 0, 0}};
    const int nk = 8;
    if (pairs(c, "navigation", n, keys, vals, 2, kv, nk) != 0)
        return -1;
    const int filter = mode == GNC_NAV_DVL || mode == GNC_NAV_TAN;
    for (int i = 0; i < nk; i++) {
        if (!kv[i].have)
            continue;
        if (!filter)
            return nfail(c, "navigation %s: %s= is for the dvl and tan filters", keys[1],
                         kv[i].key);
        if (i >= 3 && i <= 5 && mode != GNC_NAV_TAN)
            return nfail(c, "navigation %s: %s= is for tan", keys[1], kv[i].key);
        if (i <= 5 && kv[i].num < 0) /* init_dx, init_dy: either sign */
            return nfail(c, "navigation: %s=%g must not be negative", kv[i].key, kv[i].num);
    }
    gnc_nav_config *nc = &m->navcfg;
    if (kv[0].have)
        nc->current_sigma = kv[0].num;
    if (kv[1].have)
        nc->current_walk = kv[1].num;
    if (kv[2].have)
        nc->init_sigma = kv[2].num;
    if (kv[3].have) {
        if (kv[3].num != floor(kv[3].num) || kv[3].num < 10 || kv[3].num > 100000)
            return nfail(c, "navigation: particles=%g: a whole number from 10 to 100000",
                         kv[3].num);
        nc->particles = (int)kv[3].num;
    }
    if (kv[4].have) {
        if (!(kv[4].num > 0))
            return nfail(c, "navigation: interval=%g s must be positive", kv[4].num);
        nc->tan_interval = kv[4].num;
    }
    if (kv[5].have)
        nc->map_sigma = kv[5].num;
    if (kv[6].have)
        nc->init_offset[0] = kv[6].num;
    if (kv[7].have)
        nc->init_offset[1] = kv[7].num;
    m->nav = mode;
    return 1;
}

/* ------------------------------------------------------------------------
 * The changing current
 * ---------------------------------------------------------------------- */

static void toward(double speed, double deg, double out[2])
{
    out[0] = speed * cos(deg * DYN_DEG);
    out[1] = speed * sin(deg * DYN_DEG);
}

static int item_current_at(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    gnc_kv kv[] = {{"t", 0, 0, 0, 0},
                   {"speed", 0, 0, 0, 0},
                   {"toward", 0, 0, 0, 0},
                   {"w", 0, 0, 0, 0},
                   {"known", 0, 0, 0, 0}};
    const int nk = 5;
    gnc_current_field *f = &m->field;
    int known;
    if (pairs(c, "current_at", n, keys, vals, 1, kv, nk) || required(c, "current_at", kv, nk, "t") ||
        required(c, "current_at", kv, nk, "speed") ||
        required(c, "current_at", kv, nk, "toward") ||
        known_flag(c, "current_at", kv, nk, &known))
        return -1;
    if (f->nkeys == GNC_CURRENT_MAX)
        return nfail(c, "current_at: at most %d keyframes", GNC_CURRENT_MAX);
    const double prev = f->nkeys ? f->key_t[f->nkeys - 1] : 0.0;
    if (!(kv[0].num > prev))
        return nfail(c, "current_at: t=%g s must be after the previous keyframe (%g s)",
                     kv[0].num, prev);
    if (kv[1].num < 0)
        return nfail(c, "current_at: speed=%g must not be negative", kv[1].num);
    const int k = f->nkeys++;
    f->key_t[k] = kv[0].num;
    toward(kv[1].num, kv[2].num, f->key_v[k]);
    f->key_v[k][2] = kv[3].num;
    f->key_known[k] = known;
    f->active = 1;
    return 1;
}

static int item_current_depth(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    gnc_kv kv[] = {{"z", 0, 0, 0, 0}, {"scale", 0, 0, 0, 0}, {"known", 0, 0, 0, 0}};
    const int nk = 3;
    gnc_current_field *f = &m->field;
    int known;
    if (pairs(c, "current_depth", n, keys, vals, 1, kv, nk) ||
        required(c, "current_depth", kv, nk, "z") ||
        required(c, "current_depth", kv, nk, "scale") ||
        known_flag(c, "current_depth", kv, nk, &known))
        return -1;
    if (f->nlayers == GNC_CURRENT_MAX)
        return nfail(c, "current_depth: at most %d points", GNC_CURRENT_MAX);
    if (kv[0].num < 0)
        return nfail(c, "current_depth: z=%g is above the surface", kv[0].num);
    if (f->nlayers && !(kv[0].num > f->layer_z[f->nlayers - 1]))
        return nfail(c, "current_depth: z=%g m must be deeper than the previous point (%g m)",
                     kv[0].num, f->layer_z[f->nlayers - 1]);
    if (kv[1].num < 0)
        return nfail(c, "current_depth: scale=%g must not be negative", kv[1].num);
    if (f->nlayers && known != f->layers_known)
        return nfail(c, "current_depth: known=%d, but the profile's first point said known=%d "
                        "(the navigator knows the whole profile or none of it)",
                     known, f->layers_known);
    const int k = f->nlayers++;
    f->layer_z[k] = kv[0].num;
    f->layer_s[k] = kv[1].num;
    f->layers_known = known;
    f->active = 1;
    return 1;
}

static int item_current_tide(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    gnc_kv kv[] = {{"speed", 0, 0, 0, 0},
                   {"toward", 0, 0, 0, 0},
                   {"period", 0, 0, 0, 0},
                   {"phase", 0, 0, 0, 0},
                   {"known", 0, 0, 0, 0}};
    const int nk = 5;
    gnc_current_field *f = &m->field;
    int known;
    if (pairs(c, "current_tide", n, keys, vals, 1, kv, nk) ||
        required(c, "current_tide", kv, nk, "speed") ||
        required(c, "current_tide", kv, nk, "toward") ||
        required(c, "current_tide", kv, nk, "period") ||
        known_flag(c, "current_tide", kv, nk, &known))
        return -1;
    if (f->ntides == GNC_CURRENT_MAX)
        return nfail(c, "current_tide: at most %d", GNC_CURRENT_MAX);
    if (kv[0].num < 0)
        return nfail(c, "current_tide: speed=%g must not be negative", kv[0].num);
    if (!(kv[2].num > 0))
        return nfail(c, "current_tide: period=%g s must be positive", kv[2].num);
    struct gnc_tide *t = &f->tide[f->ntides++];
    toward(kv[0].num, kv[1].num, t->a);
    t->period = kv[2].num;
    t->phase = kv[3].num * DYN_DEG;
    t->known = known;
    f->active = 1;
    return 1;
}

static int item_current_jet(gnc_mission *m, const nctx *c, int n, char **keys, char **vals)
{
    gnc_kv kv[] = {{"x", 0, 0, 0, 0},     {"y", 0, 0, 0, 0},     {"heading", 0, 0, 0, 0},
                   {"width", 0, 0, 0, 0}, {"speed", 0, 0, 0, 0}, {"period", 0, 0, 0, 0},
                   {"phase", 0, 0, 0, 0}, {"known", 0, 0, 0, 0}};
    const int nk = 8;
    gnc_current_field *f = &m->field;
    int known;
    const char *it = "current_jet";
    if (pairs(c, it, n, keys, vals, 1, kv, nk) || required(c, it, kv, nk, "x") ||
        required(c, it, kv, nk, "y") || required(c, it, kv, nk, "heading") ||
        required(c, it, kv, nk, "width") || required(c, it, kv, nk, "speed") ||
        known_flag(c, it, kv, nk, &known))
        return -1;
    if (f->njets == GNC_CURRENT_MAX)
        return nfail(c, "current_jet: at most %d", GNC_CURRENT_MAX);
    if (!(kv[3].num > 0))
        return nfail(c, "current_jet: width=%g m must be positive", kv[3].num);
    if (kv[5].have && !(kv[5].num > 0))
        return nfail(c, "current_jet: period=%g s must be positive", kv[5].num);
    if (kv[6].have && !kv[5].have)
        return nfail(c, "current_jet: phase= needs period=");
    struct gnc_jet *j = &f->jet[f->njets++];
    j->x = kv[0].num;
    j->y = kv[1].num;
    toward(1.0, kv[2].num, j->dir);
    j->width = kv[3].num;
    j->speed = kv[4].num;
    j->period = kv[5].have ? kv[5].num : 0;
    j->phase = kv[6].num * DYN_DEG;
    j->known = known;
    f->active = 1;
    return 1;
}

int gnc_mission_nav_item(gnc_mission *m, const char *path, int line, int n, char **keys,
                         char **vals, gnc_error *err)
{
    const nctx c = {path, line, err};
    const char *it = keys[0];
    if (strcmp(it, "sensors") == 0)
        return item_sensors(m, &c, n, keys, vals);
    if (strcmp(it, "sensor") == 0)
        return item_sensor(m, &c, n, keys, vals);
    if (strcmp(it, "navigation") == 0)
        return item_navigation(m, &c, n, keys, vals);
    if (strcmp(it, "current_at") == 0)
        return item_current_at(m, &c, n, keys, vals);
    if (strcmp(it, "current_depth") == 0)
        return item_current_depth(m, &c, n, keys, vals);
    if (strcmp(it, "current_tide") == 0)
        return item_current_tide(m, &c, n, keys, vals);
    if (strcmp(it, "current_jet") == 0)
        return item_current_jet(m, &c, n, keys, vals);
    return 0;
}

int gnc_mission_nav_finish(gnc_mission *m, const char *path, gnc_error *err)
{
    if (m->sensor_lines && m->sensors_line && m->sensors.perfect) {
        snprintf(err->msg, sizeof err->msg,
                 "%s:%d: sensors perfect, but line %d gives a sensor model (it would be "
                 "ignored): say 'sensors noisy' or drop the sensor lines",
                 path, m->sensors_line, m->sensor_lines);
        return -1;
    }
    if (m->sensor_lines && !m->sensors_line)
        m->sensors.perfect = 0; /* a sensor model means noisy sensors */
    gnc_current_field *f = &m->field;
    memcpy(f->base, m->current, sizeof f->base);
    f->base_known = m->current_known;
    return 0;
}
