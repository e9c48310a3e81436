/* SPDX-License-Identifier: MIT
 * Mission files (docs/interfaces.md, section Missions): one item per line,
 * `#` comments, key=value words, items flown in order. Every malformed line
 * is an error "file:line: what is wrong". Surveys are expanded here into
 * their gotos; speed, radius and limits are folded into every step after
 * them. */
#include "fio.h"
#include "gnc.h"
#include "gnc_kv.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_WORDS 32
#define MAX_STEPS 200000

typedef struct word {
    char *key;
    char *val; /* NULL for a bare word */
    int used;
} word;

typedef struct parse_ctx {
    const char *path;
    int line;
    gnc_error *err;
    gnc_mission *m;
    int have_start, have_current, surfaced;
    double speed, radius;
    double min_alt, max_depth, max_time;
    /* The point the next leg starts from, and the vertical mode in force. */
    double px, py;
    int alt_mode;
    double z, alt;
} parse_ctx;

static int fail(parse_ctx *c, const char *fmt, ...)
{
    char buf[400], raw[sizeof c->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    snprintf(raw, sizeof raw, "%s:%d: %s", c->path, c->line, buf);
    fio_escape(c->err->msg, sizeof c->err->msg, raw); /* words quoted from the file: one line */
    return -1;
}

static int split_words(parse_ctx *c, char *s, word *w, int *n)
{
    *n = 0;
    char *save = NULL;
    for (char *t = strtok_r(s, " \t\r", &save); t; t = strtok_r(NULL, " \t\r", &save)) {
        if (*n == MAX_WORDS)
            return fail(c, "too many words (at most %d)", MAX_WORDS);
        char *eq = strchr(t, '=');
        w[*n].key = t;
        w[*n].val = NULL;
        w[*n].used = 0;
        if (eq) {
            *eq = '\0';
            w[*n].val = eq + 1;
            if (!*t)
                return fail(c, "'=%s': a value without a key", eq + 1);
        }
        (*n)++;
    }
    return 0;
}

/* key=value words of an item (gnc_kv.h): each known key at most once,
 * every word used, numbers finite. */
static int take_pairs(parse_ctx *c, const char *item, word *w, int n, gnc_kv *keys, int nkeys)
{
    char *k[MAX_WORDS], *v[MAX_WORDS], msg[400];
    for (int i = 0; i < n; i++) {
        k[i] = w[i].key;
        v[i] = w[i].val;
    }
    if (gnc_kv_take(item, n, k, v, 1, keys, nkeys, msg, sizeof msg) != 0)
        return fail(c, "%s", msg);
    return 0;
}

static int need(parse_ctx *c, const char *item, gnc_kv *keys, int n, const char *key, double *out)
{
    char msg[400];
    if (gnc_kv_need(item, keys, n, key, msg, sizeof msg) != 0)
        return fail(c, "%s", msg);
    *out = gnc_kv_get(keys, n, key)->num;
    return 0;
}

static int positive(parse_ctx *c, const char *item, const char *key, double v)
{
    if (!(v > 0))
        return fail(c, "%s: %s=%g must be positive", item, key, v);
    return 0;
}

static int push_step(parse_ctx *c, const gnc_step *s)
{
    gnc_mission *m = c->m;
    if (m->step_count == MAX_STEPS)
        return fail(c, "more than %d legs (a survey too fine for its area?)", MAX_STEPS);
    if (m->step_count == m->step_capacity) {
        int cap = m->step_capacity ? 2 * m->step_capacity : 16;
        gnc_step *ns = realloc(m->steps, (size_t)cap * sizeof *ns);
        if (!ns)
            return fail(c, "out of memory");
        m->steps = ns;
        m->step_capacity = cap;
    }
    m->steps[m->step_count++] = *s;
    return 0;
}

static gnc_step step_base(const parse_ctx *c, gnc_step_kind kind)
{
    gnc_step s;
    memset(&s, 0, sizeof s);
    s.kind = kind;
    s.line = c->line;
    s.x0 = s.x1 = c->px;
    s.y0 = s.y1 = c->py;
    s.altitude_mode = c->alt_mode;
    s.z = c->z;
    s.alt = c->alt;
    s.speed = c->speed;
    s.time = -1;
    s.radius = c->radius;
    s.min_altitude = c->min_alt;
    s.max_depth = c->max_depth;
    s.max_time = c->max_time;
    return s;
}

static int add_goto(parse_ctx *c, double x, double y, double speed, double time)
{
    gnc_step s = step_base(c, GNC_STEP_GOTO);
    s.x1 = x;
    s.y1 = y;
    s.speed = speed;
    s.time = time;
    c->m->planned_s += hypot(x - c->px, y - c->py) / speed;
    c->px = x;
    c->py = y;
    return push_step(c, &s);
}

/* z= or altitude=, exactly one; sets the vertical mode from here on. */
static int vertical(parse_ctx *c, const char *item, gnc_kv *keys, int n)
{
    gnc_kv *z = gnc_kv_get(keys, n, "z"), *a = gnc_kv_get(keys, n, "altitude");
    if (z->have && a->have)
        return fail(c, "%s: give z= or altitude=, not both", item);
    if (!z->have && !a->have)
        return fail(c, "%s: z= (depth) or altitude= (above the floor) is required", item);
    if (z->have) {
        if (z->num < 0)
            return fail(c, "%s: z=%g is above the surface (depth is positive down)", item,
                        z->num);
        c->alt_mode = 0;
        c->z = z->num;
    } else {
        if (positive(c, item, "altitude", a->num) != 0)
            return -1;
        c->alt_mode = 1;
        c->alt = a->num;
    }
    return 0;
}

static int item_start(parse_ctx *c, word *w, int n)
{
    if (c->have_start)
        return fail(c, "start: given twice (the initial state is set once)");
    gnc_kv keys[] = {{"x", 0, 0, 0, 0},        {"y", 0, 0, 0, 0},     {"z", 0, 0, 0, 0},
                     {"phi", 0, 0, 0, 0},      {"theta", 0, 0, 0, 0}, {"psi", 0, 0, 0, 0},
                     {"u", 0, 0, 0, 0},        {"v", 0, 0, 0, 0},     {"w", 0, 0, 0, 0},
                     {"p", 0, 0, 0, 0},        {"q", 0, 0, 0, 0},     {"r", 0, 0, 0, 0},
                     {"rudder", 0, 0, 0, 0},   {"stern", 0, 0, 0, 0}, {"bow_port", 0, 0, 0, 0},
                     {"bow_stbd", 0, 0, 0, 0}, {"bow", 0, 0, 0, 0},   {"rpm", 0, 0, 0, 0}};
    const int nk = (int)(sizeof keys / sizeof keys[0]);
    if (take_pairs(c, "start", w, n, keys, nk) != 0)
        return -1;
    if (keys[16].have && (keys[14].have || keys[15].have))
        return fail(c, "start: bow= sets both bow planes: not with bow_port= or bow_stbd=");
    dyn_state s = dyn_state_zero();
    for (int i = 0; i < 3; i++)
        s.pos[i] = keys[i].num;
    dyn_state_set_euler(&s, keys[3].num * DYN_DEG, keys[4].num * DYN_DEG, keys[5].num * DYN_DEG);
    for (int i = 0; i < 3; i++) {
        s.nu[i] = keys[6 + i].num;
        s.nu[3 + i] = keys[9 + i].num * DYN_DEG;
    }
    s.act[DYN_ACT_RUDDER] = keys[12].num * DYN_DEG;
    s.act[DYN_ACT_STERN] = keys[13].num * DYN_DEG;
    s.act[DYN_ACT_BOW_PORT] = (keys[16].have ? keys[16].num : keys[14].num) * DYN_DEG;
    s.act[DYN_ACT_BOW_STBD] = (keys[16].have ? keys[16].num : keys[15].num) * DYN_DEG;
    s.act[DYN_ACT_RPM] = keys[17].num;
    c->m->start = s;
    memcpy(c->m->start_cmd.act, s.act, sizeof s.act);
    c->have_start = 1;
    c->px = s.pos[0];
    c->py = s.pos[1];
    c->z = s.pos[2];
    return 0;
}

static int item_current(parse_ctx *c, word *w, int n)
{
    if (c->have_current)
        return fail(c, "current: given twice (the world has one constant current)");
    gnc_kv keys[] = {
        {"speed", 0, 0, 0, 0}, {"toward", 0, 0, 0, 0}, {"w", 0, 0, 0, 0}, {"known", 0, 0, 0, 0}};
    if (take_pairs(c, "current", w, n, keys, 4) != 0)
        return -1;
    double sp = 0, dir = 0;
    if (need(c, "current", keys, 4, "speed", &sp) || need(c, "current", keys, 4, "toward", &dir))
        return -1;
    if (sp < 0)
        return fail(c, "current: speed=%g must not be negative", sp);
    if (keys[3].have && keys[3].num != 0 && keys[3].num != 1)
        return fail(c, "current: known=%g: use 0 or 1", keys[3].num);
    c->m->current[0] = sp * cos(dir * DYN_DEG);
    c->m->current[1] = sp * sin(dir * DYN_DEG);
    c->m->current[2] = keys[2].num;
    c->m->current_known = keys[3].have && keys[3].num == 1;
    c->have_current = 1;
    return 0;
}

static int item_scalar(parse_ctx *c, const char *item, word *w, int n, double *out)
{
    if (n != 2 || w[1].val)
        return fail(c, "%s: expected '%s VALUE' (one number)", item, item);
    double v;
    if (gnc_kv_number(w[1].key, &v) != 0)
        return fail(c, "%s: '%s' is not a finite number", item, w[1].key);
    if (positive(c, item, "the value", v) != 0)
        return -1;
    *out = v;
    return 0;
}

static int item_limits(parse_ctx *c, word *w, int n)
{
    gnc_kv keys[] = {
        {"min_altitude", 0, 0, 0, 0}, {"max_depth", 0, 0, 0, 0}, {"max_time", 0, 0, 0, 0}};
    if (take_pairs(c, "limits", w, n, keys, 3) != 0)
        return -1;
    if (!keys[0].have && !keys[1].have && !keys[2].have)
        return fail(c, "limits: name at least one of min_altitude= max_depth= max_time=");
    for (int i = 0; i < 3; i++)
        if (keys[i].have && positive(c, "limits", keys[i].key, keys[i].num) != 0)
            return -1;
    if (keys[0].have)
        c->min_alt = keys[0].num;
    if (keys[1].have)
        c->max_depth = keys[1].num;
    if (keys[2].have)
        c->max_time = keys[2].num;
    return 0;
}

static int item_goto(parse_ctx *c, word *w, int n)
{
    gnc_kv keys[] = {{"x", 0, 0, 0, 0},        {"y", 0, 0, 0, 0},     {"z", 0, 0, 0, 0},
                     {"altitude", 0, 0, 0, 0}, {"speed", 0, 0, 0, 0}, {"time", 0, 0, 0, 0}};
    if (take_pairs(c, "goto", w, n, keys, 6) != 0)
        return -1;
    double x = 0, y = 0;
    if (need(c, "goto", keys, 6, "x", &x) || need(c, "goto", keys, 6, "y", &y) ||
        vertical(c, "goto", keys, 6) != 0)
        return -1;
    double speed = c->speed, time = -1;
    if (keys[4].have) {
        if (positive(c, "goto", "speed", keys[4].num) != 0)
            return -1;
        speed = keys[4].num;
    }
    if (keys[5].have) {
        if (positive(c, "goto", "time", keys[5].num) != 0)
            return -1;
        time = keys[5].num;
    }
    return add_goto(c, x, y, speed, time);
}

static int item_survey(parse_ctx *c, word *w, int n)
{
    gnc_kv keys[] = {{"x", 0, 0, 0, 0},     {"y", 0, 0, 0, 0},        {"length", 0, 0, 0, 0},
                     {"width", 0, 0, 0, 0}, {"spacing", 0, 0, 0, 0},  {"heading", 0, 0, 0, 0},
                     {"z", 0, 0, 0, 0},     {"altitude", 0, 0, 0, 0}, {"speed", 0, 0, 0, 0}};
    const int nk = 9;
    if (take_pairs(c, "survey", w, n, keys, nk) != 0)
        return -1;
    double x = 0, y = 0, len = 0, width = 0, spacing = 0, heading = 0;
    if (need(c, "survey", keys, nk, "x", &x) || need(c, "survey", keys, nk, "y", &y) ||
        need(c, "survey", keys, nk, "length", &len) ||
        need(c, "survey", keys, nk, "width", &width) ||
        need(c, "survey", keys, nk, "spacing", &spacing) ||
        need(c, "survey", keys, nk, "heading", &heading))
        return -1;
    if (positive(c, "survey", "length", len) || positive(c, "survey", "spacing", spacing))
        return -1;
    if (width < 0)
        return fail(c, "survey: width=%g must not be negative", width);
    if (vertical(c, "survey", keys, nk) != 0)
        return -1;
    double speed = c->speed;
    if (keys[8].have) {
        if (positive(c, "survey", "speed", keys[8].num) != 0)
            return -1;
        speed = keys[8].num;
    }
    const double lines = floor(width / spacing + 1e-9) + 1;
    if (lines > MAX_STEPS / 2)
        return fail(c, "survey: %g lines: at most %d", lines, MAX_STEPS / 2);
    /* Lines along the heading, stepping to starboard of it. */
    const double ax = cos(heading * DYN_DEG), ay = sin(heading * DYN_DEG);
    const double cx = -ay, cy = ax;
    for (int i = 0; i < (int)lines; i++) {
        const double sx = x + i * spacing * cx, sy = y + i * spacing * cy;
        const double ex = sx + len * ax, ey = sy + len * ay;
        const int fwd = i % 2 == 0;
        if (add_goto(c, fwd ? sx : ex, fwd ? sy : ey, speed, -1) != 0 ||
            add_goto(c, fwd ? ex : sx, fwd ? ey : sy, speed, -1) != 0)
            return -1;
    }
    return 0;
}

static int item_loiter(parse_ctx *c, word *w, int n)
{
    gnc_kv keys[] = {{"seconds", 0, 0, 0, 0}, {"radius", 0, 0, 0, 0}};
    if (take_pairs(c, "loiter", w, n, keys, 2) != 0)
        return -1;
    double secs = 0;
    if (need(c, "loiter", keys, 2, "seconds", &secs) || positive(c, "loiter", "seconds", secs))
        return -1;
    if (keys[1].have && positive(c, "loiter", "radius", keys[1].num) != 0)
        return -1;
    gnc_step s = step_base(c, GNC_STEP_LOITER);
    s.seconds = secs;
    s.loiter_radius = keys[1].have ? keys[1].num : 30.0;
    c->m->planned_s += secs + s.loiter_radius / c->speed;
    return push_step(c, &s);
}

/* issue 12: gps_fix [seconds=T]: surface for GPS fixes, then go on. */
static int item_gps_fix(parse_ctx *c, word *w, int n)
{
    gnc_kv keys[] = {{"seconds", 0, 0, 0, 0}};
    if (take_pairs(c, "gps_fix", w, n, keys, 1) != 0)
        return -1;
    if (keys[0].have && positive(c, "gps_fix", "seconds", keys[0].num) != 0)
        return -1;
    gnc_step s = step_base(c, GNC_STEP_FIX);
    s.seconds = keys[0].have ? keys[0].num : 60.0;
    c->m->planned_s += 2 * c->z / 0.3 + s.seconds;
    return push_step(c, &s);
}

static int item_word(parse_ctx *c, const char *item, word *w, int n, const char **out)
{
    if (n != 2 || w[1].val)
        return fail(c, "%s: expected '%s NAME' (one word)", item, item);
    *out = w[1].key;
    return 0;
}

static int parse_item(parse_ctx *c, word *w, int n)
{
    const char *it = w[0].key;
    if (w[0].val)
        return fail(c, "'%s=%s': a line starts with an item name", w[0].key, w[0].val);
    const int flown = strcmp(it, "goto") == 0 || strcmp(it, "survey") == 0 ||
                      strcmp(it, "loiter") == 0 || strcmp(it, "surface") == 0 ||
                      strcmp(it, "gps_fix") == 0;
    if (strcmp(it, "start") == 0)
        return item_start(c, w, n);
    if (!c->have_start)
        return fail(c, "%s: the mission must begin with a start line (only name may come "
                       "before it)",
                    it);
    if (c->surfaced && flown)
        return fail(c, "%s: after surface (the mission ends there)", it);
    if (strcmp(it, "current") == 0)
        return item_current(c, w, n);
    if (strcmp(it, "speed") == 0)
        return item_scalar(c, "speed", w, n, &c->speed);
    if (strcmp(it, "radius") == 0)
        return item_scalar(c, "radius", w, n, &c->radius);
    if (strcmp(it, "limits") == 0)
        return item_limits(c, w, n);
    if (strcmp(it, "goto") == 0)
        return item_goto(c, w, n);
    if (strcmp(it, "survey") == 0)
        return item_survey(c, w, n);
    if (strcmp(it, "loiter") == 0)
        return item_loiter(c, w, n);
    if (strcmp(it, "gps_fix") == 0)
        return item_gps_fix(c, w, n);
    if (strcmp(it, "surface") == 0) {
        if (n != 1)
            return fail(c, "surface: takes no keys ('%s')", w[1].key);
        gnc_step s = step_base(c, GNC_STEP_SURFACE);
        c->surfaced = 1;
        c->m->planned_s += c->z / 0.3 + 60;
        return push_step(c, &s);
    }
    /* issue 12's navigation items (navigation, sensors, current_*): gnc_navmission.c */
    char *keys[MAX_WORDS], *vals[MAX_WORDS];
    for (int i = 0; i < n; i++) {
        keys[i] = w[i].key;
        vals[i] = w[i].val;
    }
    const int nav = gnc_mission_nav_item(c->m, c->path, c->line, n, keys, vals, c->err);
    if (nav != 0)
        return nav < 0 ? -1 : 0;
    const char *name = NULL;
    if (strcmp(it, "autopilot") == 0) {
        if (item_word(c, it, w, n, &name) != 0)
            return -1;
        gnc_law law = gnc_law_find(name);
        if (law == GNC_LAW_COUNT)
            return fail(c, "autopilot: '%s': use smc or pid", name);
        c->m->law = law;
        return 0;
    }
    /* Issue 12's items: obstacle, sonar, avoid, fault, emergency (gnc_factors.c). */
    const int fr = gnc_factors_item(&c->m->fx, c->path, c->line, n, keys, vals, c->err);
    if (fr <= 0)
        return fr;
    return fail(c, "unknown item '%s' (name start current speed radius limits goto survey "
                   "loiter surface navigation autopilot obstacle sonar avoid fault emergency "
                   "sensors sensor gps_fix current_at current_depth current_tide current_jet)",
                it);
}

static int parse_line(parse_ctx *c, char *s)
{
    char *hash = strchr(s, '#');
    if (hash)
        *hash = '\0';
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    if (!*s)
        return 0;
    if (strncmp(s, "name", 4) == 0 && (s[4] == ' ' || s[4] == '\t' || s[4] == '\0' || s[4] == '\r')) {
        char *t = s + 4;
        while (*t == ' ' || *t == '\t')
            t++;
        size_t len = strlen(t);
        while (len && (t[len - 1] == ' ' || t[len - 1] == '\t' || t[len - 1] == '\r'))
            t[--len] = '\0';
        if (!len)
            return fail(c, "name: give the mission a name");
        fio_escape(c->m->name, sizeof c->m->name, t); /* printed in summaries and panels */
        return 0;
    }
    word w[MAX_WORDS];
    int n;
    if (split_words(c, s, w, &n) != 0)
        return -1;
    return n ? parse_item(c, w, n) : 0;
}

int gnc_mission_parse(const char *text, size_t len, const char *path, gnc_mission *m,
                      gnc_error *err)
{
    memset(m, 0, sizeof *m);
    snprintf(m->path, sizeof m->path, "%s", path);
    m->start = dyn_state_zero();
    m->nav = GNC_NAV_DEAD_RECKONING;
    m->law = GNC_LAW_SMC;
    gnc_factors_defaults(&m->fx);
    gnc_sensor_defaults(&m->sensors);
    gnc_nav_config_defaults(&m->navcfg);
    parse_ctx c = {.path = path, .err = err, .m = m, .speed = 1.5, .radius = 10,
                   .min_alt = -1, .max_depth = -1, .max_time = -1};
    /* Lines of any length: one buffer, grown to the longest line. */
    char *buf = NULL;
    size_t cap = 0;
    size_t i = 0;
    c.line = 0;
    while (i < len) {
        c.line++;
        const char *nl = memchr(text + i, '\n', len - i);
        const size_t j = nl ? (size_t)(nl - text) : len;
        const size_t n = j - i;
        if (memchr(text + i, '\0', n)) {
            fail(&c, "a NUL byte (not a text file?)");
            break;
        }
        if (n + 1 > cap) {
            char *nb = realloc(buf, n + 1);
            if (!nb) {
                fail(&c, "out of memory for a line of %zu characters", n);
                break;
            }
            buf = nb;
            cap = n + 1;
        }
        memcpy(buf, text + i, n);
        buf[n] = '\0';
        if (parse_line(&c, buf) != 0)
            break;
        i = j + 1;
    }
    free(buf);
    if (i < len) {
        gnc_mission_free(m);
        return -1;
    }
    c.line++;
    if (!c.have_start) {
        snprintf(err->msg, sizeof err->msg, "%s:%d: no start line (the initial state is required)",
                 path, c.line > 1 ? c.line - 1 : 1);
        gnc_mission_free(m);
        return -1;
    }
    if (gnc_mission_nav_finish(m, path, err) != 0) {
        gnc_mission_free(m);
        return -1;
    }
    if (m->step_count == 0) {
        snprintf(err->msg, sizeof err->msg,
                 "%s:%d: nothing to fly (no goto, survey, loiter, gps_fix or surface)", path,
                 c.line > 1 ? c.line - 1 : 1);
        gnc_mission_free(m);
        return -1;
    }
    return 0;
}

int gnc_mission_load(const char *path, gnc_mission *m, gnc_error *err)
{
    memset(m, 0, sizeof *m);
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, len = 0;
    char *text = malloc(cap);
    if (!text) {
        fclose(f);
        snprintf(err->msg, sizeof err->msg, "%s: out of memory", path);
        return -1;
    }
    for (;;) {
        if (len == cap) {
            if (cap > (64u << 20)) {
                free(text);
                fclose(f);
                snprintf(err->msg, sizeof err->msg, "%s: larger than 64 MiB", path);
                return -1;
            }
            char *nt = realloc(text, cap * 2);
            if (!nt) {
                free(text);
                fclose(f);
                snprintf(err->msg, sizeof err->msg, "%s: out of memory", path);
                return -1;
            }
            text = nt;
            cap *= 2;
        }
        size_t got = fread(text + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(text);
        snprintf(err->msg, sizeof err->msg, "%s: read error", path);
        return -1;
    }
    int rc = gnc_mission_parse(text, len, path, m, err);
    free(text);
    return rc;
}

void gnc_mission_free(gnc_mission *m)
{
    free(m->steps);
    m->steps = NULL;
    m->step_count = m->step_capacity = 0;
}
