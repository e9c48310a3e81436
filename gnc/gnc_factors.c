/* SPDX-License-Identifier: MIT
 * Mission factors (issue 12), part one: the mission items of obstacles,
 * the sonar, the replanner and faults (docs/interfaces.md, Missions), and
 * the faults themselves: when they strike, what they do to the actuators
 * and the sensors, and how the pilot reacts (docs/autonomy.md, "Faults").
 *
 * Everything is a function of the pilot's own state and the true state it
 * is given, so a mission with faults is as deterministic as one without. */
#include "gnc_factors.h"
#include "gnc_kv.h"
#include "fio.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- names ------------------------------------------------------------- */

/* The names are dynamics' (dyn_faults.c holds the one table: gnc may use
 * dynamics, never the reverse): the fin and propeller kinds it applies,
 * then the sensor kinds it carries on a tape's sensor_fault lines. */
_Static_assert(GNC_FAULT_RUDDER_JAM == (int)DYN_FAULT_RUDDER_JAM &&
                   GNC_FAULT_STERN_JAM == (int)DYN_FAULT_STERN_JAM &&
                   GNC_FAULT_BOW_JAM == (int)DYN_FAULT_BOW_JAM &&
                   GNC_FAULT_RUDDER_LOST == (int)DYN_FAULT_RUDDER_LOST &&
                   GNC_FAULT_STERN_LOST == (int)DYN_FAULT_STERN_LOST &&
                   GNC_FAULT_BOW_LOST == (int)DYN_FAULT_BOW_LOST &&
                   GNC_FAULT_PROP_LOST == (int)DYN_FAULT_PROP_LOST &&
                   GNC_FAULT_PROP_LIMIT == (int)DYN_FAULT_PROP_LIMIT &&
                   GNC_FAULT_DEPTH_DROPOUT == (int)DYN_FAULT_KIND_COUNT &&
                   GNC_FAULT_KIND_COUNT == DYN_FAULT_KIND_COUNT + DYN_SENSOR_FAULT_COUNT,
               "gnc_fault_kind is dyn_fault_kind, then the sensor faults");

const char *gnc_fault_kind_name(gnc_fault_kind k)
{
    if ((int)k >= 0 && (int)k < DYN_FAULT_KIND_COUNT)
        return dyn_fault_kind_name((int)k);
    return dyn_sensor_fault_name((int)k - DYN_FAULT_KIND_COUNT);
}

gnc_fault_kind gnc_fault_kind_find(const char *name)
{
    for (int i = 0; i < GNC_FAULT_KIND_COUNT; i++)
        if (strcmp(name, gnc_fault_kind_name((gnc_fault_kind)i)) == 0)
            return (gnc_fault_kind)i;
    return GNC_FAULT_KIND_COUNT;
}

static const char *const cond_names[GNC_COND_COUNT] = {"t", "depth", "altitude", "x", "y",
                                                       "speed"};

void gnc_factors_defaults(gnc_mission_factors *f)
{
    memset(f, 0, sizeof *f);
    gnc_sonar_config *c = &f->sonar;
    c->enabled = 1;
    c->beams = 15;
    c->rows = 3;
    c->width = 60 * DYN_DEG;
    c->height = 20 * DYN_DEG;
    c->tilt = 0;
    c->range = 100;
    c->rate_hz = 2;
    c->noise = 0.1;
    c->noise_frac = 0.005;
    f->avoid = 1;
    f->clearance = 10;
    f->emergency = GNC_EMERGENCY_SURFACE;
}

/* ---- parsing ----------------------------------------------------------- */

typedef struct fx_ctx {
    const char *path;
    int line;
    gnc_error *err;
} fx_ctx;

static int fail(const fx_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(const fx_ctx *c, const char *fmt, ...)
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

/* An item's key=value words (gnc_kv.h): each key known (numbers unless
 * is_word), at most once. */
static int take(const fx_ctx *c, const char *item, int n, char *const *keys, char *const *vals,
                gnc_kv *kv, int nkv)
{
    char msg[400];
    if (gnc_kv_take(item, n, keys, vals, 1, kv, nkv, msg, sizeof msg) != 0)
        return fail(c, "%s", msg);
    return 0;
}

static int need(const fx_ctx *c, const char *item, gnc_kv *kv, int n, const char *key)
{
    char msg[400];
    if (gnc_kv_need(item, kv, n, key, msg, sizeof msg) != 0)
        return fail(c, "%s", msg);
    return 0;
}

static int positive(const fx_ctx *c, const char *item, gnc_kv *k)
{
    if (k->have && !(k->num > 0))
        return fail(c, "%s: %s=%g must be positive", item, k->key, k->num);
    return 0;
}

static int item_obstacle(gnc_mission_factors *f, const fx_ctx *c, int n, char *const *keys,
                         char *const *vals)
{
    gnc_kv kv[] = {{"shape", 1, 0, 0, 0},   {"x", 0, 0, 0, 0},      {"y", 0, 0, 0, 0},
                {"z", 0, 0, 0, 0},       {"radius", 0, 0, 0, 0}, {"length", 0, 0, 0, 0},
                {"width", 0, 0, 0, 0},   {"height", 0, 0, 0, 0}, {"heading", 0, 0, 0, 0},
                {"material", 1, 0, 0, 0}, {"name", 1, 0, 0, 0}};
    const int nk = (int)(sizeof kv / sizeof kv[0]);
    if (take(c, "obstacle", n, keys, vals, kv, nk) != 0)
        return -1;
    if (f->obstacle_count == GNC_MAX_OBSTACLES)
        return fail(c, "obstacle: more than %d obstacles", GNC_MAX_OBSTACLES);
    if (need(c, "obstacle", kv, nk, "shape") || need(c, "obstacle", kv, nk, "x") ||
        need(c, "obstacle", kv, nk, "y") || need(c, "obstacle", kv, nk, "z"))
        return -1;
    dyn_obstacle o;
    memset(&o, 0, sizeof o);
    const char *shape = kv[0].str;
    int s = 0;
    while (s < DYN_OBST_SHAPE_COUNT && strcmp(shape, dyn_obstacle_shape_name((dyn_obstacle_shape)s)))
        s++;
    if (s == DYN_OBST_SHAPE_COUNT)
        return fail(c, "obstacle: shape='%s': use sphere, cylinder or box", shape);
    o.shape = s;
    o.c[0] = kv[1].num;
    o.c[1] = kv[2].num;
    o.c[2] = kv[3].num;
    /* Which size keys each shape takes. */
    static const char *const want[DYN_OBST_SHAPE_COUNT][3] = {
        {"radius", NULL, NULL}, {"radius", "height", NULL}, {"length", "width", "height"}};
    const char *sizes[] = {"radius", "length", "width", "height", "heading"};
    for (int i = 0; i < 5; i++) {
        gnc_kv *k = gnc_kv_get(kv, nk, sizes[i]);
        int wanted = s == DYN_OBST_BOX && i == 4;
        for (int j = 0; j < 3; j++)
            wanted |= want[s][j] && strcmp(want[s][j], sizes[i]) == 0;
        if (k->have && !wanted)
            return fail(c, "obstacle: a %s takes no %s=", shape, sizes[i]);
        if (!k->have && wanted && i < 4)
            return fail(c, "obstacle: a %s needs %s=", shape, sizes[i]);
        if (i < 4 && positive(c, "obstacle", k) != 0)
            return -1;
    }
    o.radius = kv[4].num;
    if (s == DYN_OBST_CYLINDER)
        o.half[2] = kv[7].num / 2;
    if (s == DYN_OBST_BOX) {
        o.half[0] = kv[5].num / 2;
        o.half[1] = kv[6].num / 2;
        o.half[2] = kv[7].num / 2;
        o.yaw = kv[8].num * DYN_DEG;
    }
    o.material = DYN_MAT_ROCK;
    if (kv[9].have) {
        int m = 0;
        while (m < DYN_MAT_COUNT && strcmp(kv[9].str, dyn_material_name((dyn_material)m)))
            m++;
        if (m != DYN_MAT_ROCK && m != DYN_MAT_SAND && m != DYN_MAT_CONCRETE)
            return fail(c, "obstacle: material='%s': use rock, sand or concrete", kv[9].str);
        o.material = m;
    }
    if (kv[10].have) {
        if (strlen(kv[10].str) >= sizeof o.name)
            return fail(c, "obstacle: name='%s': at most %zu characters", kv[10].str,
                        sizeof o.name - 1);
        snprintf(o.name, sizeof o.name, "%s", kv[10].str);
    } else {
        snprintf(o.name, sizeof o.name, "obstacle %d", f->obstacle_count + 1);
    }
    char why[200];
    if (dyn_obstacle_finish(&o, why, sizeof why) != 0)
        return fail(c, "obstacle: %s", why);
    f->obstacle_lines[f->obstacle_count] = c->line;
    f->obstacles[f->obstacle_count++] = o;
    return 0;
}

static int item_sonar(gnc_mission_factors *f, const fx_ctx *c, int n, char *const *keys,
                      char *const *vals)
{
    if (n == 2 && !vals[1] && (strcmp(keys[1], "off") == 0 || strcmp(keys[1], "on") == 0)) {
        f->sonar.enabled = strcmp(keys[1], "on") == 0;
        return 0;
    }
    gnc_kv kv[] = {{"beams", 0, 0, 0, 0}, {"rows", 0, 0, 0, 0},  {"width", 0, 0, 0, 0},
                {"height", 0, 0, 0, 0}, {"tilt", 0, 0, 0, 0}, {"range", 0, 0, 0, 0},
                {"rate", 0, 0, 0, 0},  {"noise", 0, 0, 0, 0}, {"noise_frac", 0, 0, 0, 0}};
    const int nk = (int)(sizeof kv / sizeof kv[0]);
    if (take(c, "sonar", n, keys, vals, kv, nk) != 0)
        return -1;
    gnc_sonar_config *s = &f->sonar;
    for (int i = 0; i < 2; i++)
        if (kv[i].have && (kv[i].num != floor(kv[i].num) || kv[i].num < 1))
            return fail(c, "sonar: %s=%g: a whole number, at least 1", kv[i].key, kv[i].num);
    const int beams = kv[0].have ? (int)kv[0].num : s->beams;
    const int rows = kv[1].have ? (int)kv[1].num : s->rows;
    if ((double)beams * rows > GNC_SONAR_MAX_BEAMS)
        return fail(c, "sonar: %d beams x %d rows: at most %d in all", beams, rows,
                    GNC_SONAR_MAX_BEAMS);
    if (kv[2].have && !(kv[2].num >= 0 && kv[2].num <= 180))
        return fail(c, "sonar: width=%g: 0 to 180 degrees", kv[2].num);
    if (kv[3].have && !(kv[3].num >= 0 && kv[3].num <= 90))
        return fail(c, "sonar: height=%g: 0 to 90 degrees", kv[3].num);
    if (kv[4].have && !(fabs(kv[4].num) <= 45))
        return fail(c, "sonar: tilt=%g: -45 to 45 degrees", kv[4].num);
    if (positive(c, "sonar", &kv[5]) || positive(c, "sonar", &kv[6]))
        return -1;
    if (kv[5].have && kv[5].num > 1000)
        return fail(c, "sonar: range=%g: at most 1000 m", kv[5].num);
    for (int i = 7; i < 9; i++)
        if (kv[i].have && !(kv[i].num >= 0))
            return fail(c, "sonar: %s=%g must not be negative", kv[i].key, kv[i].num);
    s->enabled = 1;
    s->beams = beams;
    s->rows = rows;
    if (kv[2].have)
        s->width = kv[2].num * DYN_DEG;
    if (kv[3].have)
        s->height = kv[3].num * DYN_DEG;
    if (kv[4].have)
        s->tilt = kv[4].num * DYN_DEG;
    if (kv[5].have)
        s->range = kv[5].num;
    if (kv[6].have)
        s->rate_hz = kv[6].num;
    if (kv[7].have)
        s->noise = kv[7].num;
    if (kv[8].have)
        s->noise_frac = kv[8].num;
    return 0;
}

static int item_avoid(gnc_mission_factors *f, const fx_ctx *c, int n, char *const *keys,
                      char *const *vals)
{
    if (n == 2 && !vals[1] && (strcmp(keys[1], "off") == 0 || strcmp(keys[1], "on") == 0)) {
        f->avoid = strcmp(keys[1], "on") == 0;
        return 0;
    }
    gnc_kv kv[] = {{"clearance", 0, 0, 0, 0}};
    if (take(c, "avoid", n, keys, vals, kv, 1) != 0)
        return -1;
    if (!kv[0].have)
        return fail(c, "avoid: expected 'avoid on', 'avoid off' or 'avoid clearance=M'");
    if (!(kv[0].num >= 2 && kv[0].num <= 200))
        return fail(c, "avoid: clearance=%g: 2 to 200 m", kv[0].num);
    f->avoid = 1;
    f->clearance = kv[0].num;
    return 0;
}

/* when=VAR>VALUE or VAR<VALUE */
static int parse_when(const fx_ctx *c, const char *s, gnc_fault *ft)
{
    const char *op = strpbrk(s, "<>");
    if (!op)
        return fail(c, "fault: when='%s': expected VAR>VALUE or VAR<VALUE (VAR: depth "
                       "altitude x y speed)",
                    s);
    char var[32];
    const size_t len = (size_t)(op - s);
    if (len == 0 || len >= sizeof var)
        return fail(c, "fault: when='%s': no quantity before '%c'", s, *op);
    memcpy(var, s, len);
    var[len] = '\0';
    int v = 1;
    while (v < GNC_COND_COUNT && strcmp(var, cond_names[v]) != 0)
        v++;
    if (v == GNC_COND_COUNT)
        return fail(c, "fault: when='%s': unknown quantity '%s' (depth altitude x y speed; "
                       "for a time use at=)",
                    s, var);
    double val;
    if (gnc_kv_number(op + 1, &val) != 0)
        return fail(c, "fault: when='%s': '%s' is not a finite number", s, op + 1);
    ft->cond_var = v;
    ft->cond_above = *op == '>';
    ft->cond_value = val;
    return 0;
}

static int item_fault(gnc_mission_factors *f, const fx_ctx *c, int n, char *const *keys,
                      char *const *vals)
{
    gnc_kv kv[] = {{"kind", 1, 0, 0, 0},  {"at", 0, 0, 0, 0},       {"when", 1, 0, 0, 0},
                {"angle", 0, 0, 0, 0}, {"fraction", 0, 0, 0, 0}, {"rate", 0, 0, 0, 0}};
    const int nk = (int)(sizeof kv / sizeof kv[0]);
    if (take(c, "fault", n, keys, vals, kv, nk) != 0)
        return -1;
    if (f->fault_count == GNC_MAX_FAULTS)
        return fail(c, "fault: more than %d faults", GNC_MAX_FAULTS);
    if (need(c, "fault", kv, nk, "kind"))
        return -1;
    const gnc_fault_kind k = gnc_fault_kind_find(kv[0].str);
    if (k == GNC_FAULT_KIND_COUNT) {
        char known[400] = "";
        for (int j = 0; j < GNC_FAULT_KIND_COUNT; j++) {
            const size_t len = strlen(known);
            snprintf(known + len, sizeof known - len, "%s%s", j ? " " : "",
                     gnc_fault_kind_name((gnc_fault_kind)j));
        }
        return fail(c, "fault: kind='%s': unknown (%s)", kv[0].str, known);
    }
    gnc_fault ft;
    memset(&ft, 0, sizeof ft);
    ft.kind = k;
    ft.line = c->line;
    if (kv[1].have == kv[2].have)
        return fail(c, "fault: give at=T (mission time, s) or when=VAR>VALUE, one of them");
    if (kv[1].have) {
        if (!(kv[1].num >= 0))
            return fail(c, "fault: at=%g must not be negative", kv[1].num);
        ft.cond_var = GNC_COND_TIME;
        ft.cond_above = 1;
        ft.cond_value = kv[1].num;
    } else if (parse_when(c, kv[2].str, &ft) != 0) {
        return -1;
    }
    const int jam = k == GNC_FAULT_RUDDER_JAM || k == GNC_FAULT_STERN_JAM || k == GNC_FAULT_BOW_JAM;
    const int drift = k == GNC_FAULT_DEPTH_DRIFT || k == GNC_FAULT_COMPASS_DRIFT;
    if (kv[3].have != jam)
        return fail(c, jam ? "fault: %s needs angle= (degrees)" : "fault: %s takes no angle=",
                    kv[0].str);
    if (kv[4].have != (k == GNC_FAULT_PROP_LIMIT))
        return fail(c, k == GNC_FAULT_PROP_LIMIT ? "fault: %s needs fraction= (of RPM_MAX)"
                                                 : "fault: %s takes no fraction=",
                    kv[0].str);
    if (kv[5].have != drift)
        return fail(c, drift ? "fault: %s needs rate= (m/s or deg/s)" : "fault: %s takes no rate=",
                    kv[0].str);
    if (jam) {
        if (!(fabs(kv[3].num) <= 90))
            return fail(c, "fault: angle=%g: -90 to 90 degrees (the fin's limit clips it)",
                        kv[3].num);
        ft.value = kv[3].num * DYN_DEG;
    } else if (k == GNC_FAULT_PROP_LIMIT) {
        if (!(kv[4].num >= 0 && kv[4].num < 1))
            return fail(c, "fault: fraction=%g: 0 to below 1", kv[4].num);
        ft.value = kv[4].num;
    } else if (drift) {
        ft.value = k == GNC_FAULT_COMPASS_DRIFT ? kv[5].num * DYN_DEG : kv[5].num;
    }
    f->faults[f->fault_count++] = ft;
    return 0;
}

int gnc_factors_item(gnc_mission_factors *f, const char *path, int line, int n,
                     char *const *keys, char *const *vals, gnc_error *err)
{
    const fx_ctx c = {path, line, err};
    const char *it = keys[0];
    if (strcmp(it, "obstacle") == 0)
        return item_obstacle(f, &c, n, keys, vals);
    if (strcmp(it, "sonar") == 0)
        return item_sonar(f, &c, n, keys, vals);
    if (strcmp(it, "avoid") == 0)
        return item_avoid(f, &c, n, keys, vals);
    if (strcmp(it, "fault") == 0)
        return item_fault(f, &c, n, keys, vals);
    if (strcmp(it, "emergency") == 0) {
        if (n != 2 || vals[1])
            return fail(&c, "emergency: expected 'emergency surface' or 'emergency return'");
        if (strcmp(keys[1], "surface") == 0)
            f->emergency = GNC_EMERGENCY_SURFACE;
        else if (strcmp(keys[1], "return") == 0)
            f->emergency = GNC_EMERGENCY_RETURN;
        else
            return fail(&c, "emergency: '%s': use surface or return", keys[1]);
        f->emergency_line = line;
        return 0;
    }
    return 1;
}

int gnc_obstacles_load(const char *path, gnc_mission_factors *f, gnc_error *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    char buf[4096];
    int line = 0, rc = 0;
    const fx_ctx c0 = {path, 0, err};
    while (rc == 0 && fgets(buf, sizeof buf, fp)) {
        fx_ctx c = c0;
        c.line = ++line;
        const size_t len = strlen(buf);
        if (len == sizeof buf - 1 && buf[len - 1] != '\n') {
            rc = fail(&c, "line longer than %zu characters", sizeof buf - 2);
            break;
        }
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = '\0';
        char *keys[40], *vals[40], *save = NULL;
        int n = 0;
        for (char *t = strtok_r(buf, " \t\r\n", &save); t; t = strtok_r(NULL, " \t\r\n", &save)) {
            if (n == 40) {
                rc = fail(&c, "too many words (at most 40)");
                break;
            }
            char *eq = strchr(t, '=');
            keys[n] = t;
            vals[n] = NULL;
            if (eq) {
                *eq = '\0';
                vals[n] = eq + 1;
            }
            n++;
        }
        if (rc || n == 0)
            continue;
        if (strcmp(keys[0], "obstacle") != 0 || vals[0]) {
            rc = fail(&c, "'%s': an obstacle file has only obstacle lines", keys[0]);
            break;
        }
        rc = item_obstacle(f, &c, n, keys, vals);
    }
    if (rc == 0 && ferror(fp)) {
        snprintf(err->msg, sizeof err->msg, "%s: read error", path);
        rc = -1;
    }
    fclose(fp);
    return rc;
}

/* ---- faults in flight --------------------------------------------------- */

void gnc_fx_init(gnc_pilot *p)
{
    gnc_pilot_factors *x = &p->fx;
    memset(x, 0, sizeof *x);
    x->sonar.cfg = p->m->fx.sonar;
    x->sonar.nearest = -1;
    x->rpm_limit = p->v->act_max[DYN_ACT_RPM];
}

void gnc_pilot_set_seed(gnc_pilot *p, uint64_t seed) { p->fx.seed = seed; }

void gnc_pilot_contact(gnc_pilot *p, double t, int obstacle, double speed, double depth)
{
    p->fx.contacts++;
    const gnc_mission_factors *f = &p->m->fx;
    const char *name = obstacle >= 0 && obstacle < f->obstacle_count
                           ? f->obstacles[obstacle].name
                           : "obstacle";
    const gnc_step *st = gnc_fx_current(p);
    if (!st && p->step >= 0 && p->step < p->m->step_count)
        st = &p->m->steps[p->step];
    gnc_pilot_event(p, t, "collision", st ? st->line : 0,
                    "%s (line %d): %.2f m/s approach, %.3f m deep", name,
                    obstacle >= 0 && obstacle < f->obstacle_count ? f->obstacle_lines[obstacle] : 0,
                    speed, depth);
}

/* Fault i of the pilot: the mission's, then those struck live. */
static const gnc_fault *fault_of(const gnc_pilot *p, int i)
{
    const gnc_mission_factors *f = &p->m->fx;
    return i < f->fault_count ? &f->faults[i] : &p->fx.live[i - f->fault_count];
}

static int fault_total(const gnc_pilot *p) { return p->m->fx.fault_count + p->fx.live_count; }

int gnc_pilot_strike_fault(gnc_pilot *p, double t, int kind, double value)
{
    gnc_pilot_factors *x = &p->fx;
    if (kind < 0 || kind >= GNC_FAULT_KIND_COUNT || !isfinite(value) || !isfinite(t) ||
        x->live_count == GNC_MAX_LIVE_FAULTS)
        return -1;
    gnc_fault *ft = &x->live[x->live_count++];
    memset(ft, 0, sizeof *ft);
    ft->kind = kind;
    ft->line = 0; /* no mission line: the events say "struck from the window" */
    ft->cond_var = GNC_COND_TIME;
    ft->cond_above = 1;
    ft->cond_value = t;
    ft->value = value;
    return 0;
}

static double cond_value(const gnc_pilot *p, const dyn_state *s, int var, double t)
{
    switch (var) {
    case GNC_COND_TIME: return t;
    case GNC_COND_DEPTH: return s->pos[2];
    case GNC_COND_ALTITUDE: return p->meas.has_altitude ? p->meas.altitude : NAN;
    case GNC_COND_X: return s->pos[0];
    case GNC_COND_Y: return s->pos[1];
    default: return s->nu[0];
    }
}

#define JAM_PITCH (5.0 * DYN_DEG) /* the pitch a held stern plane may cause */
#define FAULT_U_MIN 0.5           /* m/s: the slowest a leg is flown */
#define BOW_SURFACE_U 0.8         /* m/s: surfacing on the bow planes alone (fastest rise measured: 0.017 m/s) */

/* What the vehicle does about a fault: the fin and propeller faults hold
 * the actuator; the autopilot is told (it knows its actuators' positions),
 * so that the bow planes take depth when the stern planes are gone, and a
 * fault nothing can fly through starts the emergency plan. */
static void strike(gnc_pilot *p, int i, double t)
{
    gnc_pilot_factors *x = &p->fx;
    const gnc_fault *ft = fault_of(p, i);
    x->fault_on[i] = 1;
    x->fault_t[i] = t;
    const dyn_vehicle *v = p->v;
    const char *name = gnc_fault_kind_name((gnc_fault_kind)ft->kind);
    char what[160] = "";
    int fatal = 0;
    switch (ft->kind) {
    case GNC_FAULT_RUDDER_JAM:
    case GNC_FAULT_RUDDER_LOST: {
        const double a = ft->kind == GNC_FAULT_RUDDER_JAM ? ft->value : 0;
        const double lim = v->act_max[DYN_ACT_RUDDER];
        x->jammed |= 1u << DYN_ACT_RUDDER;
        x->jam[DYN_ACT_RUDDER] = a > lim ? lim : a < -lim ? -lim : a;
        snprintf(what, sizeof what, "rudder held at %.1f deg: the vehicle cannot steer",
                 x->jam[DYN_ACT_RUDDER] / DYN_DEG);
        fatal = 1;
        break;
    }
    case GNC_FAULT_STERN_JAM:
    case GNC_FAULT_STERN_LOST: {
        const double a = ft->kind == GNC_FAULT_STERN_JAM ? ft->value : 0;
        const double lim = v->act_max[DYN_ACT_STERN];
        x->jammed |= 1u << DYN_ACT_STERN;
        x->jam[DYN_ACT_STERN] = a > lim ? lim : a < -lim ? -lim : a;
        p->ap.stern_out = 1;
        /* The held planes pitch the vehicle by theta = -Md ds / M_theta
         * (the dive model at the design speed; Md grows as U^2, the
         * restoring moment does not): slow to where that is at most
         * JAM_PITCH, so that the bow planes can hold the depth. */
        const gnc_smc_loop *dl = &p->ap.d.dive;
        const double ds = fabs(x->jam[DYN_ACT_STERN]);
        double u = p->ref.u;
        if (ds > 0 && fabs(dl->b[0]) > 0)
            u = p->ap.d.U * sqrt(JAM_PITCH * fabs(dl->A[0][1]) / (fabs(dl->b[0]) * ds));
        if (u < p->ref.u) {
            x->u_fault = u;
            snprintf(what, sizeof what,
                     "stern planes held at %.1f deg: slowing to %.2f m/s, the bow planes take "
                     "depth",
                     x->jam[DYN_ACT_STERN] / DYN_DEG, u < FAULT_U_MIN ? FAULT_U_MIN : u);
            if (u < FAULT_U_MIN) {
                snprintf(what, sizeof what,
                         "stern planes held at %.1f deg: they pitch the vehicle beyond %.0f deg "
                         "at any speed the fins still steer at",
                         x->jam[DYN_ACT_STERN] / DYN_DEG, JAM_PITCH / DYN_DEG);
                fatal = 1;
            }
        } else {
            snprintf(what, sizeof what, "stern planes held at %.1f deg: the bow planes take depth",
                     x->jam[DYN_ACT_STERN] / DYN_DEG);
        }
        break;
    }
    case GNC_FAULT_BOW_JAM:
    case GNC_FAULT_BOW_LOST: {
        const double a = ft->kind == GNC_FAULT_BOW_JAM ? ft->value : 0;
        const double lim = v->act_max[DYN_ACT_BOW_PORT];
        x->jammed |= 1u << DYN_ACT_BOW_PORT | 1u << DYN_ACT_BOW_STBD;
        x->jam[DYN_ACT_BOW_PORT] = x->jam[DYN_ACT_BOW_STBD] = a > lim ? lim : a < -lim ? -lim : a;
        snprintf(what, sizeof what, "bow planes held at %.1f deg: the stern planes hold depth",
                 x->jam[DYN_ACT_BOW_PORT] / DYN_DEG);
        break;
    }
    case GNC_FAULT_PROP_LOST:
        x->rpm_limit = 0;
        snprintf(what, sizeof what, "propeller stopped: no way on, no control");
        fatal = 1;
        break;
    case GNC_FAULT_PROP_LIMIT:
        if (ft->value * v->act_max[DYN_ACT_RPM] < x->rpm_limit)
            x->rpm_limit = ft->value * v->act_max[DYN_ACT_RPM];
        snprintf(what, sizeof what, "propeller limited to %.0f rpm: legs flown at most %.2f m/s",
                 x->rpm_limit, 0.97 * x->rpm_limit * 0.012 * 2 * DYN_PI / 60);
        break;
    case GNC_FAULT_DEPTH_DROPOUT:
        x->sensor.dropout |= GNC_DROP_DEPTH;
        x->held_depth = p->meas.depth;
        snprintf(what, sizeof what, "no pressure depth: depth dead-reckoned from attitude and "
                                    "speed; the mission cannot go on");
        fatal = 1;
        break;
    case GNC_FAULT_COMPASS_DROPOUT:
        x->sensor.dropout |= GNC_DROP_COMPASS;
        x->held_psi = p->meas.psi;
        snprintf(what, sizeof what, "no compass: heading from the yaw-rate gyro; the mission "
                                    "cannot go on");
        fatal = 1;
        break;
    case GNC_FAULT_ALTIMETER_DROPOUT:
        x->sensor.dropout |= GNC_DROP_ALTIMETER;
        snprintf(what, sizeof what, "no altimeter: altitude legs on the chart, min_altitude "
                                    "not checked");
        break;
    case GNC_FAULT_SONAR_DROPOUT:
        x->sensor.dropout |= GNC_DROP_SONAR;
        snprintf(what, sizeof what, "no sonar returns: obstacles unseen");
        break;
    case GNC_FAULT_DEPTH_DRIFT:
        snprintf(what, sizeof what, "pressure depth drifting %g m/s (undetected)", ft->value);
        break;
    case GNC_FAULT_COMPASS_DRIFT:
        snprintf(what, sizeof what, "compass drifting %g deg/s (undetected)", ft->value / DYN_DEG);
        break;
    default:
        break;
    }
    gnc_pilot_event(p, t, "fault", ft->line, "%s%s: %s", name,
                    ft->line > 0 ? "" : " (struck from the window)", what);
    if (fatal && !x->emergency && p->phase == GNC_PHASE_RUNNING) {
        char why[220], src[40] = "struck from the window";
        if (ft->line > 0)
            snprintf(src, sizeof src, "line %d", ft->line);
        snprintf(why, sizeof why, "fault %s (%s): %s", name, src, what);
        x->emergency = 1;
        x->diverge_s = 0;
        gnc_replan_emergency(p, t, why);
    }
}

/* The sensor faults on the measurement: dropouts keep a dead-reckoned
 * value (depth from the vertical speed, heading from the yaw rate), drifts
 * add their growing bias. */
static void apply_sensor_faults(gnc_pilot *p, double t, double h)
{
    gnc_pilot_factors *x = &p->fx;
    gnc_meas *m = &p->meas;
    x->sensor.depth_bias = x->sensor.heading_bias = 0;
    for (int i = 0; i < fault_total(p); i++) {
        if (!x->fault_on[i])
            continue;
        const double dt_on = t - x->fault_t[i];
        const gnc_fault *ft = fault_of(p, i);
        if (ft->kind == GNC_FAULT_DEPTH_DRIFT)
            x->sensor.depth_bias += ft->value * dt_on;
        if (ft->kind == GNC_FAULT_COMPASS_DRIFT)
            x->sensor.heading_bias += ft->value * dt_on;
    }
    m->depth += x->sensor.depth_bias;
    m->psi = atan2(sin(m->psi + x->sensor.heading_bias), cos(m->psi + x->sensor.heading_bias));
    if (x->sensor.dropout & GNC_DROP_DEPTH) {
        const double zdot = m->R[2][0] * m->nu[0] + m->R[2][1] * m->nu[1] + m->R[2][2] * m->nu[2];
        x->held_depth += zdot * h;
        m->depth = x->held_depth;
    }
    if (x->sensor.dropout & GNC_DROP_COMPASS) {
        /* psi_dot = (q sin phi + r cos phi) / cos theta */
        const double c = cos(m->theta);
        if (fabs(c) > 1e-3)
            x->held_psi += (m->nu[4] * sin(m->phi) + m->nu[5] * cos(m->phi)) / c * h;
        x->held_psi = atan2(sin(x->held_psi), cos(x->held_psi));
        m->psi = x->held_psi;
    }
    if (x->sensor.dropout & GNC_DROP_ALTIMETER)
        m->has_altitude = 0;
    if (x->sensor.heading_bias != 0 || (x->sensor.dropout & GNC_DROP_COMPASS)) {
        /* The rotation the navigator uses follows the compass. */
        dyn_state q = dyn_state_zero();
        dyn_state_set_euler(&q, m->phi, m->theta, m->psi);
        dyn_state_rotation(&q, m->R);
    }
}

void gnc_fx_sense(gnc_pilot *p, const dyn_state *s, double t, double h)
{
    gnc_pilot_factors *x = &p->fx;
    for (int i = 0; i < fault_total(p); i++) {
        if (x->fault_on[i])
            continue;
        const gnc_fault *ft = fault_of(p, i);
        const double val = cond_value(p, s, ft->cond_var, t);
        const int due = ft->cond_var == GNC_COND_TIME ? t >= ft->cond_value - 1e-9
                        : ft->cond_above              ? val > ft->cond_value
                                                      : val < ft->cond_value;
        if (due)
            strike(p, i, t);
    }
    apply_sensor_faults(p, t, h);
    const gnc_sonar_config *sc = &x->sonar.cfg;
    if (sc->enabled && p->env) {
        long every = lround(p->rate_hz / sc->rate_hz);
        if (every < 1)
            every = 1;
        if ((p->updates - 1) % every == 0) {
            if (x->sensor.dropout & GNC_DROP_SONAR) {
                x->sonar.count = 0;
                x->sonar.nearest = -1;
                x->sonar.t = t;
            } else {
                gnc_sonar_scan(&x->sonar, p->v, s, p->env, &p->nav, &p->meas, x->seed, t);
            }
            x->sonar.scans++;
            if (p->phase == GNC_PHASE_RUNNING && p->m->fx.avoid)
                gnc_replan_obstacles(p, t);
        }
    }
}

/* The depth error of a vehicle with a fin fault: when it has grown for
 * FAULT_DIVERGE_S while beyond FAULT_DEPTH_ERR, the bow planes (or the
 * stern planes) cannot hold the depth: the emergency plan. */
#define FAULT_DEPTH_ERR 3.0  /* m */
#define FAULT_DIVERGE_S 20.0 /* s */

/* A vehicle that does not rise while it surfaces with its stern planes
 * held (jammed nose down, or lost: the bow planes alone): the NPS AUV II
 * is neutral and carries no drop weight, so when the depth has not come
 * up by STUCK_RISE for STUCK_S the pilot stops the propeller (so as not
 * to drive it deeper) and ends the mission there, aborted. */
#define STUCK_S 120.0  /* s */
#define STUCK_RISE 0.5 /* m */
static void surfacing_watch(gnc_pilot *p, double t, double h)
{
    gnc_pilot_factors *x = &p->fx;
    const double z = p->meas.depth;
    if (x->stuck_s == 0 || z < x->stuck_z - STUCK_RISE) {
        x->stuck_z = z; /* the best depth so far, and when */
        x->stuck_s = h > 0 ? h : 1e-9;
        return;
    }
    x->stuck_s += h;
    if (x->stuck_s < STUCK_S)
        return;
    p->phase = GNC_PHASE_DONE;
    p->ref.stop = 1;
    p->aborted = 1;
    const gnc_step *st = p->step >= 0 && p->step < p->m->step_count ? &p->m->steps[p->step] : NULL;
    if (!p->abort_reason[0])
        snprintf(p->abort_reason, sizeof p->abort_reason,
                 "fault: the stern planes held, the bow planes cannot bring the vehicle up");
    const size_t len = strlen(p->abort_reason);
    const char tail[] = "; it cannot surface";
    if (len + sizeof tail <= sizeof p->abort_reason && !strstr(p->abort_reason, tail))
        memcpy(p->abort_reason + len, tail, sizeof tail);
    gnc_pilot_event(p, t, "abort", st ? st->line : 0,
                    "cannot surface: at %.1f m, not %.1f m higher in %.0f s with the stern planes "
                    "held; propeller stopped",
                    z, STUCK_RISE, STUCK_S);
    gnc_pilot_event(p, t, "done", st ? st->line : 0, "aborted: %s", p->abort_reason);
}

void gnc_fx_guide(gnc_pilot *p, double t, double h)
{
    gnc_pilot_factors *x = &p->fx;
    /* The propeller's limit: the speed it can still give, with the
     * autopilot's headroom. */
    const double u_lim = 0.97 * x->rpm_limit * 0.012 * 2 * DYN_PI / 60;
    if (x->rpm_limit < p->v->act_max[DYN_ACT_RPM] && p->ref.u > u_lim)
        p->ref.u = u_lim > FAULT_U_MIN ? u_lim : FAULT_U_MIN;
    if (x->u_fault > 0 && p->ref.u > x->u_fault)
        p->ref.u = x->u_fault > FAULT_U_MIN ? x->u_fault : FAULT_U_MIN;
    const int surfacing =
        (p->phase == GNC_PHASE_ABORTING && !x->returning) ||
        (p->phase == GNC_PHASE_RUNNING && p->step >= 0 && p->step < p->m->step_count &&
         !gnc_fx_current(p) && p->m->steps[p->step].kind == GNC_STEP_SURFACE);
    if (surfacing && (x->jammed & (1u << DYN_ACT_STERN))) {
        /* Surfacing on the bow planes alone, slower: at 1.5 m/s their lift
         * is cancelled by the hull's (it pitches the nose down 1.7 deg);
         * slower, the restoring moment, which does not scale with U^2,
         * keeps the hull level and the planes' lift tells (the vehicle
         * rises 0.017 m/s at 0.8 m/s, 0.013 at 0.5, 0.015 at 1.1). */
        p->ref.u = BOW_SURFACE_U;
        surfacing_watch(p, t, h);
        return;
    }
    if (!(x->jammed & (1u << DYN_ACT_STERN | 1u << DYN_ACT_BOW_PORT)) || x->emergency ||
        p->phase != GNC_PHASE_RUNNING)
        return;
    const double ez = fabs(p->meas.depth - p->ref.z);
    if (ez > FAULT_DEPTH_ERR && ez > x->last_ez)
        x->diverge_s += h;
    else if (ez < x->last_ez)
        x->diverge_s = 0;
    x->last_ez = ez;
    if (x->diverge_s >= FAULT_DIVERGE_S) {
        char why[220];
        snprintf(why, sizeof why,
                 "fault: with the %s held the depth error grew for %.0f s to %.1f m: the "
                 "vehicle cannot hold its depth",
                 (x->jammed & (1u << DYN_ACT_STERN)) ? "stern planes" : "bow planes",
                 x->diverge_s, ez);
        x->emergency = 1;
        x->diverge_s = 0;
        gnc_replan_emergency(p, t, why);
    }
}

void gnc_fx_actuate(gnc_pilot *p, dyn_command *cmd)
{
    const gnc_pilot_factors *x = &p->fx;
    for (int a = 0; a < DYN_ACT_RPM; a++)
        if (x->jammed & (1u << a))
            cmd->act[a] = x->jam[a];
    if (cmd->act[DYN_ACT_RPM] > x->rpm_limit)
        cmd->act[DYN_ACT_RPM] = x->rpm_limit;
    if (cmd->act[DYN_ACT_RPM] < -x->rpm_limit)
        cmd->act[DYN_ACT_RPM] = -x->rpm_limit;
}
