/* SPDX-License-Identifier: MIT
 * Tapes: the thesis's recorder format (interfaces.md, docs/tapes.md).
 *
 *   # auvsim tape 1
 *   init u=2.5 z=10 rpm=1989.4368
 *   5.0 rudder=15
 *   end 60.0
 *
 * Parsed line by line with line-numbered errors; angles are degrees in the
 * file and radians in memory. The player applies events in file order, each
 * at the first step whose start time reaches the event's stamp (within a
 * millionth of a step, so that t = n dt meets an event stamped n dt despite
 * the rounding of n dt). The writer flushes every line.
 */
#include "dyn.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define DEG (DYN_PI / 180.0)

/* Keys of a tape line. Actuator keys come first, in dyn_actuator order. */
enum {
    K_RUDDER, K_STERN, K_BOW_PORT, K_BOW_STBD, K_RPM, K_BOW,
    K_X, K_Y, K_Z, K_PHI, K_THETA, K_PSI, K_U, K_V, K_W, K_P, K_Q, K_R,
    K_QW, K_QX, K_QY, K_QZ, /* the attitude's quaternion, exactly (init only) */
    K_COUNT
};
static const char *const key_names[K_COUNT] = {
    "rudder", "stern", "bow_port", "bow_stbd", "rpm", "bow",
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    "qw", "qx", "qy", "qz"};
/* Keys allowed on change lines: the actuators (and bow = both bow planes). */
static int key_is_command(int k) { return k <= K_BOW; }
/* Keys in degrees (or deg/s) in the file. */
static int key_is_angle(int k)
{
    return k <= K_BOW_STBD || k == K_BOW || (k >= K_PHI && k <= K_PSI) || (k >= K_P && k <= K_R);
}

static void verr(dyn_error *err, const char *path, int line, const char *fmt, ...)
{
    if (!err)
        return;
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char raw[sizeof err->msg];
    if (line > 0)
        snprintf(raw, sizeof raw, "%s:%d: %s", path, line, msg);
    else
        snprintf(raw, sizeof raw, "%s: %s", path, msg);
    fio_escape(err->msg, sizeof err->msg, raw); /* control bytes from the file: one line */
}

/* Levenshtein distance of short strings (did-you-mean). */
static int lev(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 31 || lb > 31)
        return 100;
    int d[32][32];
    for (size_t i = 0; i <= la; i++)
        d[i][0] = (int)i;
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        for (size_t j = 1; j <= lb; j++) {
            int best = d[i - 1][j - 1] + (tolower((unsigned char)a[i - 1]) !=
                                          tolower((unsigned char)b[j - 1]));
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            d[i][j] = best;
        }
    }
    return d[la][lb];
}

static const char *suggest_key(const char *k, int commands_only)
{
    const char *best = NULL;
    int best_d = 100;
    for (int i = 0; i < K_COUNT; i++) {
        if (commands_only && !key_is_command(i))
            continue;
        int d = lev(k, key_names[i]);
        if (d < best_d) {
            best_d = d;
            best = key_names[i];
        }
    }
    size_t len = strlen(k);
    return best_d <= 2 && (size_t)best_d < len ? best : NULL;
}

static int find_key(const char *k)
{
    for (int i = 0; i < K_COUNT; i++)
        if (strcmp(k, key_names[i]) == 0)
            return i;
    return -1;
}

/* 0 ok, -1 not a number, -2 NaN or infinite. */
static int parse_number(const char *s, double *out)
{
    const char *p = s;
    if (*p == '+' || *p == '-')
        p++;
    if (strncasecmp(p, "inf", 3) == 0 || strncasecmp(p, "nan", 3) == 0)
        return -2;
    if (!(isdigit((unsigned char)*p) || (*p == '.' && isdigit((unsigned char)p[1]))))
        return -1;
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (*end != '\0')
        return -1;
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return -2;
    *out = v;
    return 0;
}

static int number_error(dyn_error *err, const char *path, int line, const char *what,
                        const char *tok, int rc)
{
    if (rc == -2)
        verr(err, path, line, "%s: '%.40s' is not a finite number (NaN or inf)", what, tok);
    else if (*tok == '\0')
        verr(err, path, line, "%s: missing number", what);
    else
        verr(err, path, line, "%s: '%.40s' is not a number", what, tok);
    return -1;
}

int dyn_tape_push(dyn_tape *tape, double t, int key, double value, int line)
{
    if (tape->event_count == tape->event_capacity) {
        int cap = tape->event_capacity ? tape->event_capacity * 2 : 32;
        dyn_tape_event *ne = realloc(tape->events, (size_t)cap * sizeof *ne);
        if (!ne)
            return -1;
        tape->events = ne;
        tape->event_capacity = cap;
    }
    tape->events[tape->event_count++] = (dyn_tape_event){t, key, value, line};
    return 0;
}

void dyn_tape_free(dyn_tape *tape)
{
    if (!tape)
        return;
    free(tape->events);
    tape->events = NULL;
    tape->event_count = tape->event_capacity = 0;
    free(tape->faults);
    tape->faults = NULL;
    tape->fault_count = tape->fault_capacity = 0;
    free(tape->sensor_faults);
    tape->sensor_faults = NULL;
    tape->sensor_fault_count = tape->sensor_fault_capacity = 0;
}

double dyn_tape_duration(const dyn_tape *tape)
{
    if (tape->has_end)
        return tape->end;
    double last = tape->event_count > 0 ? tape->events[tape->event_count - 1].t : 0.0;
    if (tape->fault_count > 0 && tape->faults[tape->fault_count - 1].t > last)
        last = tape->faults[tape->fault_count - 1].t;
    if (tape->sensor_fault_count > 0 && tape->sensor_faults[tape->sensor_fault_count - 1].t > last)
        last = tape->sensor_faults[tape->sensor_fault_count - 1].t;
    /* At most the longest tape, so that the tape recorded from this run
     * (its `end` this duration) reads back. */
    return fmin(last + 10.0, DYN_TAPE_MAX_TIME);
}

/* The parser's state between lines. */
typedef struct tape_ctx {
    const char *path;
    dyn_error *err;
    dyn_tape *tape;
    int init_line, end_line, last_line;
    double last_t;
    int seen_content;
} tape_ctx;

/* An init state value beyond the bounds of dyn.h (DYN_TAPE_MAX_*): says so. */
static int state_out_of_range(tape_ctx *c, int line, int k, const char *key, const char *text,
                              double v)
{
    double lim;
    const char *unit, *name;
    if (k >= K_QW)
        return 0; /* a quaternion: its norm is checked with the four (parse_init) */
    if (k >= K_X && k <= K_Z)
        lim = DYN_TAPE_MAX_POS, unit = "m", name = "DYN_TAPE_MAX_POS";
    else if (k >= K_PHI && k <= K_PSI)
        lim = DYN_TAPE_MAX_ANGLE, unit = "deg", name = "DYN_TAPE_MAX_ANGLE";
    else if (k >= K_U && k <= K_W)
        lim = DYN_TAPE_MAX_SPEED, unit = "m/s", name = "DYN_TAPE_MAX_SPEED";
    else if (k >= K_P)
        lim = DYN_TAPE_MAX_RATE, unit = "deg/s", name = "DYN_TAPE_MAX_RATE";
    else
        return 0; /* actuators saturate at the vehicle's limits, with a warning */
    if (fabs(v) <= lim)
        return 0;
    verr(c->err, c->path, line, "%s=%.40s is beyond +-%g %s (%s): not a vehicle's state", key,
         text, lim, unit, name);
    return 1;
}

/* A time beyond DYN_TAPE_MAX_TIME: says so. */
static int time_out_of_range(tape_ctx *c, int line, const char *what, const char *text, double t)
{
    if (t <= DYN_TAPE_MAX_TIME)
        return 0;
    verr(c->err, c->path, line, "%s %.40s s is beyond the longest tape, %g s (DYN_TAPE_MAX_TIME)",
         what, text, DYN_TAPE_MAX_TIME);
    return 1;
}

/* Parse the key=value tokens of one line (tokens from *p on). vals gets the
 * values in file units; set marks the keys given. */
static int parse_pairs(tape_ctx *c, int line, char *p, int commands_only, double vals[K_COUNT],
                       int set[K_COUNT], int *count)
{
    *count = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\0')
            return 0;
        char *tok = p;
        while (*p && *p != ' ' && *p != '\t')
            p++;
        if (*p)
            *p++ = '\0';
        char *eq = strchr(tok, '=');
        if (!eq) {
            verr(c->err, c->path, line, "expected key=value, found '%.40s'", tok);
            return -1;
        }
        *eq = '\0';
        int k = find_key(tok);
        if (k < 0) {
            const char *s = suggest_key(tok, commands_only);
            if (s)
                verr(c->err, c->path, line, "unknown key '%.40s' (did you mean '%s'?)", tok, s);
            else
                verr(c->err, c->path, line, "unknown key '%.40s' (keys: %s)", tok,
                     commands_only ? "rudder stern bow_port bow_stbd bow rpm"
                                   : "x y z phi theta psi qw qx qy qz u v w p q r rudder stern "
                                     "bow_port bow_stbd bow rpm");
            return -1;
        }
        if (commands_only && !key_is_command(k)) {
            verr(c->err, c->path, line,
                 "'%s' may only be set on the init line (a change line sets the actuator "
                 "commands: rudder stern bow_port bow_stbd bow rpm)",
                 tok);
            return -1;
        }
        double v = 0;
        int rc = parse_number(eq + 1, &v);
        if (rc != 0)
            return number_error(c->err, c->path, line, tok, eq + 1, rc);
        if (!commands_only && state_out_of_range(c, line, k, tok, eq + 1, v))
            return -1;
        /* bow sets both bow planes; a plane set twice on one line is an error. */
        int targets[2] = {k, -1};
        if (k == K_BOW) {
            targets[0] = K_BOW_PORT;
            targets[1] = K_BOW_STBD;
        }
        for (int i = 0; i < 2 && targets[i] >= 0; i++) {
            int t = targets[i];
            if (set[t]) {
                verr(c->err, c->path, line, "'%s' is set twice on this line%s", key_names[t],
                     k == K_BOW || set[t] == 2 ? " (bow= sets both bow planes)" : "");
                return -1;
            }
            set[t] = k == K_BOW ? 2 : 1;
            vals[t] = v;
        }
        (*count)++;
    }
}

/* qw qx qy qz on the init line: the attitude exactly (a tape recorded
 * mid-flight: Euler angles in decimal degrees do not give back the
 * quaternion's bits, and the replay would not be the flight's). All four or
 * none; a unit quaternion; phi theta psi, when given too, the same
 * attitude. s has the Euler angles' attitude; it gets the quaternion's. */
static int init_quaternion(tape_ctx *c, int line, const double vals[K_COUNT],
                           const int set[K_COUNT], dyn_state *s)
{
    const int n = set[K_QW] + set[K_QX] + set[K_QY] + set[K_QZ];
    if (n == 0)
        return 0;
    if (n != 4) {
        verr(c->err, c->path, line, "init: qw qx qy qz come together (the attitude's quaternion)");
        return -1;
    }
    const double q[4] = {vals[K_QW], vals[K_QX], vals[K_QY], vals[K_QZ]};
    const double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(fabs(norm - 1) <= 1e-9)) {
        verr(c->err, c->path, line, "init: qw qx qy qz is not a unit quaternion (its norm is %.9g)",
             norm);
        return -1;
    }
    if (set[K_PHI] || set[K_THETA] || set[K_PSI]) {
        double same = 0, opposite = 0; /* q and -q are one attitude */
        for (int i = 0; i < 4; i++) {
            same = fmax(same, fabs(s->quat[i] - q[i]));
            opposite = fmax(opposite, fabs(s->quat[i] + q[i]));
        }
        if (!(fmin(same, opposite) <= 1e-9)) {
            verr(c->err, c->path, line, "init: phi theta psi and qw qx qy qz are not the same "
                 "attitude");
            return -1;
        }
    }
    for (int i = 0; i < 4; i++)
        s->quat[i] = q[i];
    return 0;
}

static int parse_init(tape_ctx *c, int line, char *rest)
{
    double vals[K_COUNT] = {0};
    int set[K_COUNT] = {0}, count = 0;
    if (parse_pairs(c, line, rest, 0, vals, set, &count) != 0)
        return -1;
    dyn_state s = dyn_state_zero();
    s.pos[0] = vals[K_X];
    s.pos[1] = vals[K_Y];
    s.pos[2] = vals[K_Z];
    s.nu[0] = vals[K_U];
    s.nu[1] = vals[K_V];
    s.nu[2] = vals[K_W];
    s.nu[3] = vals[K_P] * DEG;
    s.nu[4] = vals[K_Q] * DEG;
    s.nu[5] = vals[K_R] * DEG;
    for (int a = 0; a < DYN_ACT_RPM; a++)
        s.act[a] = vals[a] * DEG;
    s.act[DYN_ACT_RPM] = vals[K_RPM];
    dyn_state_set_euler(&s, vals[K_PHI] * DEG, vals[K_THETA] * DEG, vals[K_PSI] * DEG);
    if (init_quaternion(c, line, vals, set, &s) != 0)
        return -1;
    c->tape->init = s;
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        c->tape->init_cmd.act[a] = s.act[a];
    return 0;
}

static int push_fault(dyn_tape *tape, const dyn_tape_fault *f)
{
    if (tape->fault_count == tape->fault_capacity) {
        const int cap = tape->fault_capacity ? tape->fault_capacity * 2 : 8;
        dyn_tape_fault *nf = realloc(tape->faults, (size_t)cap * sizeof *nf);
        if (!nf)
            return -1;
        tape->faults = nf;
        tape->fault_capacity = cap;
    }
    tape->faults[tape->fault_count++] = *f;
    return 0;
}

/* The key=value words of a fault or sensor_fault line (`what`), each into
 * the slot of its key among keys[] (n of them, listed in `known` for the
 * error): a word without '=', an unknown key or a key given twice is an
 * error; refuse(key) names keys to refuse with a reason of their own. */
typedef struct fault_keys {
    const char *what;                /* "fault", "sensor_fault" */
    const char *const *keys;         /* the keys, slot i for keys[i] */
    int n;
    const char *known;               /* "kind angle fraction" */
    const char *(*refuse)(const char *key); /* NULL, or why key is refused */
} fault_keys;

static int tokenise_fault(tape_ctx *c, int line, char *p, const fault_keys *fk,
                          const char **slots)
{
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\0')
            return 0;
        char *tok = p;
        while (*p && *p != ' ' && *p != '\t')
            p++;
        if (*p)
            *p++ = '\0';
        char *eq = strchr(tok, '=');
        if (!eq) {
            verr(c->err, c->path, line, "%s: expected key=value, found '%.40s'", fk->what, tok);
            return -1;
        }
        *eq = '\0';
        int k = 0;
        while (k < fk->n && strcmp(tok, fk->keys[k]) != 0)
            k++;
        const char *why = k == fk->n && fk->refuse ? fk->refuse(tok) : NULL;
        if (why) {
            verr(c->err, c->path, line, "%s: %s= %s", fk->what, tok, why);
            return -1;
        }
        if (k == fk->n) {
            verr(c->err, c->path, line, "%s: unknown key '%.40s' (keys: %s)", fk->what, tok,
                 fk->known);
            return -1;
        }
        if (slots[k]) {
            verr(c->err, c->path, line, "%s: %s given twice", fk->what, tok);
            return -1;
        }
        slots[k] = eq + 1;
    }
}

/* A tape's fault strikes at its line's time: a mission's at= and when= are refused. */
static const char *fault_refuse(const char *key)
{
    return strcmp(key, "at") == 0 || strcmp(key, "when") == 0
               ? "is a mission's: a tape's fault strikes at its line's time"
               : NULL;
}

/* `T fault kind=K [angle=DEG | fraction=F]` (docs/tapes.md, "Faults"):
 * the mission's fault item, struck at the line's time. */
static int parse_fault(tape_ctx *c, int line, double t, char *p)
{
    static const char *const keys[] = {"kind", "angle", "fraction"};
    static const fault_keys fk = {"fault", keys, 3, "kind angle fraction", fault_refuse};
    const char *slots[3] = {NULL, NULL, NULL};
    if (tokenise_fault(c, line, p, &fk, slots) != 0)
        return -1;
    const char *kind = slots[0], *angle = slots[1], *fraction = slots[2];
    char kinds[200];
    dyn_fault_kind_list(kinds, sizeof kinds);
    if (!kind) {
        verr(c->err, c->path, line, "fault: kind= is required (%s)", kinds);
        return -1;
    }
    dyn_tape_fault f = {t, dyn_fault_kind_find(kind), 0, line};
    if (f.kind == DYN_FAULT_KIND_COUNT) {
        const size_t n = strlen(kind);
        const int sensor = (n > 8 && strcmp(kind + n - 8, "_dropout") == 0) ||
                           (n > 6 && strcmp(kind + n - 6, "_drift") == 0);
        if (sensor)
            verr(c->err, c->path, line,
                 "fault: kind='%.40s' is a sensor fault: a tape drives the actuators (give it "
                 "as a mission's fault item)",
                 kind);
        else
            verr(c->err, c->path, line, "fault: kind='%.40s': unknown (%s)", kind, kinds);
        return -1;
    }
    const int takes = dyn_fault_kind_takes(f.kind);
    if ((angle != NULL) != (takes == DYN_FAULT_TAKES_ANGLE)) {
        verr(c->err, c->path, line, angle ? "fault: %s takes no angle=" : "fault: %s needs angle= (degrees)", kind);
        return -1;
    }
    if ((fraction != NULL) != (takes == DYN_FAULT_TAKES_FRACTION)) {
        verr(c->err, c->path, line,
             fraction ? "fault: %s takes no fraction=" : "fault: %s needs fraction= (of RPM_MAX)",
             kind);
        return -1;
    }
    if (angle) {
        double a = 0;
        const int rc = parse_number(angle, &a);
        if (rc != 0)
            return number_error(c->err, c->path, line, "fault: angle", angle, rc);
        if (!(fabs(a) <= 90)) {
            verr(c->err, c->path, line, "fault: angle=%.40s: -90 to 90 degrees (the fin's limit "
                 "clips it)", angle);
            return -1;
        }
        f.value = a * DEG;
    }
    if (fraction) {
        double fr = 0;
        const int rc = parse_number(fraction, &fr);
        if (rc != 0)
            return number_error(c->err, c->path, line, "fault: fraction", fraction, rc);
        if (!(fr >= 0 && fr < 1)) {
            verr(c->err, c->path, line, "fault: fraction=%.40s: 0 to below 1", fraction);
            return -1;
        }
        f.value = fr;
    }
    if (push_fault(c->tape, &f) != 0) {
        verr(c->err, c->path, line, "out of memory");
        return -1;
    }
    return 0;
}

/* `T sensor_fault kind=K [rate=R]` (docs/tapes.md, "Faults"): what struck
 * the autopilot's sensors in the recorded flight; carried, never applied. */
static int parse_sensor_fault(tape_ctx *c, int line, double t, char *p)
{
    static const char *const keys[] = {"kind", "rate"};
    static const fault_keys fk = {"sensor_fault", keys, 2, "kind rate", NULL};
    const char *slots[2] = {NULL, NULL};
    if (tokenise_fault(c, line, p, &fk, slots) != 0)
        return -1;
    const char *kind = slots[0], *rate = slots[1];
    char kinds[200] = "";
    for (int i = 0; i < DYN_SENSOR_FAULT_COUNT; i++) {
        const size_t n = strlen(kinds);
        snprintf(kinds + n, sizeof kinds - n, "%s%s", i ? " " : "", dyn_sensor_fault_name(i));
    }
    if (!kind) {
        verr(c->err, c->path, line, "sensor_fault: kind= is required (%s)", kinds);
        return -1;
    }
    dyn_tape_sensor_fault f = {t, dyn_sensor_fault_find(kind), 0, line};
    if (f.kind == DYN_SENSOR_FAULT_COUNT) {
        verr(c->err, c->path, line, "sensor_fault: kind='%.40s': unknown (%s)", kind, kinds);
        return -1;
    }
    const int takes = dyn_sensor_fault_takes_rate(f.kind);
    if ((rate != NULL) != takes) {
        verr(c->err, c->path, line,
             rate ? "sensor_fault: %s takes no rate=" : "sensor_fault: %s needs rate= (m/s, or "
                                                        "deg/s for the compass)",
             kind);
        return -1;
    }
    if (rate) {
        const int rc = parse_number(rate, &f.value);
        if (rc != 0)
            return number_error(c->err, c->path, line, "sensor_fault: rate", rate, rc);
        if (strcmp(kind, "compass_drift") == 0)
            f.value *= DEG;
    }
    dyn_tape *tape = c->tape;
    if (tape->sensor_fault_count == tape->sensor_fault_capacity) {
        const int cap = tape->sensor_fault_capacity ? tape->sensor_fault_capacity * 2 : 8;
        dyn_tape_sensor_fault *nf = realloc(tape->sensor_faults, (size_t)cap * sizeof *nf);
        if (!nf) {
            verr(c->err, c->path, line, "out of memory");
            return -1;
        }
        tape->sensor_faults = nf;
        tape->sensor_fault_capacity = cap;
    }
    tape->sensor_faults[tape->sensor_fault_count++] = f;
    return 0;
}

static int parse_change(tape_ctx *c, int line, const char *ttok, char *rest)
{
    double t = 0;
    int rc = parse_number(ttok, &t);
    if (rc != 0)
        return number_error(c->err, c->path, line, "time", ttok, rc);
    if (t < 0) {
        verr(c->err, c->path, line, "negative time %.40s", ttok);
        return -1;
    }
    if (time_out_of_range(c, line, "time", ttok, t))
        return -1;
    if (t < c->last_t) {
        verr(c->err, c->path, line, "time %.40s is before %.17g on line %d (times must not "
             "decrease)", ttok, c->last_t, c->last_line);
        return -1;
    }
    while (*rest == ' ' || *rest == '\t')
        rest++;
    if (strncmp(rest, "fault", 5) == 0 && (rest[5] == '\0' || rest[5] == ' ' || rest[5] == '\t')) {
        if (parse_fault(c, line, t, rest + 5) != 0)
            return -1;
        c->last_t = t;
        c->last_line = line;
        return 0;
    }
    if (strncmp(rest, "sensor_fault", 12) == 0 &&
        (rest[12] == '\0' || rest[12] == ' ' || rest[12] == '\t')) {
        if (parse_sensor_fault(c, line, t, rest + 12) != 0)
            return -1;
        c->last_t = t;
        c->last_line = line;
        return 0;
    }
    double vals[K_COUNT] = {0};
    int set[K_COUNT] = {0}, count = 0;
    if (parse_pairs(c, line, rest, 1, vals, set, &count) != 0)
        return -1;
    if (count == 0) {
        verr(c->err, c->path, line, "a change line needs at least one key=value after its time");
        return -1;
    }
    /* Events in the order written; bow= expands to port then starboard. */
    for (int a = 0; a < DYN_ACT_COUNT; a++) {
        if (!set[a])
            continue;
        double v = a == DYN_ACT_RPM ? vals[a] : vals[a] * DEG;
        if (dyn_tape_push(c->tape, t, a, v, line) != 0) {
            verr(c->err, c->path, line, "out of memory");
            return -1;
        }
    }
    c->last_t = t;
    c->last_line = line;
    return 0;
}

/* One line, comment already removed. */
static int parse_line(tape_ctx *c, int line, char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    if (n == 0)
        return 0;
    char *first = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (*s)
        *s++ = '\0';
    if (c->end_line && strcmp(first, "end") == 0) {
        verr(c->err, c->path, line, "duplicate end (first on line %d)", c->end_line);
        return -1;
    }
    if (c->end_line) {
        verr(c->err, c->path, line, "nothing but comments may follow 'end' (line %d)",
             c->end_line);
        return -1;
    }
    if (strcmp(first, "init") == 0) {
        if (c->init_line) {
            verr(c->err, c->path, line, "duplicate init (first on line %d)", c->init_line);
            return -1;
        }
        c->init_line = line;
        c->tape->init_line = line;
        return parse_init(c, line, s);
    }
    if (!c->init_line) {
        verr(c->err, c->path, line, "the tape must start with an 'init' line (found '%.40s')",
             first);
        return -1;
    }
    if (strcmp(first, "end") == 0) {
        while (*s == ' ' || *s == '\t')
            s++;
        char *tt = s;
        while (*s && *s != ' ' && *s != '\t')
            s++;
        if (*s) {
            *s++ = '\0';
            while (*s == ' ' || *s == '\t')
                s++;
            if (*s) {
                verr(c->err, c->path, line, "unexpected '%.40s' after 'end %.40s'", s, tt);
                return -1;
            }
        }
        double t = 0;
        int rc = parse_number(tt, &t);
        if (rc != 0)
            return number_error(c->err, c->path, line, "end", tt, rc);
        if (t < 0) {
            verr(c->err, c->path, line, "negative time %.40s", tt);
            return -1;
        }
        if (time_out_of_range(c, line, "end", tt, t))
            return -1;
        if (t < c->last_t) {
            verr(c->err, c->path, line, "end %.40s is before the last change at %.17g (line %d)",
                 tt, c->last_t, c->last_line);
            return -1;
        }
        c->end_line = line;
        c->tape->has_end = 1;
        c->tape->end = t;
        return 0;
    }
    if (isdigit((unsigned char)first[0]) || first[0] == '.' || first[0] == '-' ||
        first[0] == '+' || strncasecmp(first, "inf", 3) == 0 || strncasecmp(first, "nan", 3) == 0)
        return parse_change(c, line, first, s);
    if (strchr(first, '=')) {
        verr(c->err, c->path, line, "a change line starts with its time (found '%.40s')", first);
        return -1;
    }
    verr(c->err, c->path, line, "expected 'init', a time or 'end', found '%.40s'", first);
    return -1;
}

int dyn_tape_parse(const char *text, size_t len, const char *path, dyn_tape *tape,
                   dyn_error *err)
{
    if (!path)
        path = "<tape>";
    memset(tape, 0, sizeof *tape);
    tape->init = dyn_state_zero();
    tape_ctx c = {path, err, tape, 0, 0, 0, 0.0, 0};
    char *buf = malloc(len + 1);
    if (!buf) {
        verr(err, path, 0, "out of memory");
        return -1;
    }
    memcpy(buf, text, len);
    buf[len] = '\0';
    int line = 1, rc = 0;
    size_t pos = 0;
    while (pos < len && rc == 0) {
        char *s = buf + pos;
        char *nl = memchr(s, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - s) : len - pos;
        s[n] = '\0';
        if (strlen(s) != n) {
            verr(err, path, line, "a NUL byte: this is not a text file");
            rc = -1;
            break;
        }
        char *hash = strchr(s, '#');
        if (hash) {
            /* "# auvsim tape N" names the format version. */
            int version = 0;
            if (!c.init_line && sscanf(hash, "# auvsim tape %d", &version) == 1 && version != 1) {
                verr(err, path, line, "tape format version %d is not supported (this auvsim "
                     "reads version 1)", version);
                rc = -1;
                break;
            }
            *hash = '\0';
        }
        rc = parse_line(&c, line, s);
        pos += n + 1;
        line++;
    }
    if (rc == 0 && !c.init_line) {
        verr(err, path, 0, "missing 'init' line (a tape starts with its initial state)");
        rc = -1;
    }
    free(buf);
    if (rc != 0) {
        dyn_tape_free(tape);
        memset(tape, 0, sizeof *tape);
    }
    return rc;
}

int dyn_tape_load(const char *path, dyn_tape *tape, dyn_error *err)
{
    memset(tape, 0, sizeof *tape);
    FILE *f = fopen(path, "rb");
    if (!f) {
        verr(err, path, 0, "cannot open: %s", strerror(errno));
        return -1;
    }
    size_t cap = 1 << 14, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (len == cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf || bad) {
        verr(err, path, 0, bad ? "read error" : "out of memory");
        free(buf);
        return -1;
    }
    int rc = dyn_tape_parse(buf, len, path, tape, err);
    free(buf);
    return rc;
}

/* ------------------------------------------------------------------------
 * Player
 * ---------------------------------------------------------------------- */

void dyn_tape_player_init(dyn_tape_player *p, const dyn_tape *tape)
{
    p->tape = tape;
    p->next = 0;
    p->next_fault = 0;
    p->next_sensor_fault = 0;
}

int dyn_tape_player_sensor_faults(dyn_tape_player *p, double t, double dt, int *first)
{
    const dyn_tape *tape = p->tape;
    const double limit = t + 1e-6 * fabs(dt);
    *first = p->next_sensor_fault;
    while (p->next_sensor_fault < tape->sensor_fault_count &&
           tape->sensor_faults[p->next_sensor_fault].t <= limit)
        p->next_sensor_fault++;
    return p->next_sensor_fault - *first;
}

int dyn_tape_player_faults(dyn_tape_player *p, double t, double dt, dyn_faults *f)
{
    const dyn_tape *tape = p->tape;
    const double limit = t + 1e-6 * fabs(dt);
    int n = 0;
    while (p->next_fault < tape->fault_count && tape->faults[p->next_fault].t <= limit) {
        const dyn_tape_fault *tf = &tape->faults[p->next_fault++];
        dyn_faults_strike(f, tf->kind, tf->value);
        n++;
    }
    return n;
}

int dyn_tape_player_advance(dyn_tape_player *p, double t, double dt, dyn_command *cmd)
{
    const dyn_tape *tape = p->tape;
    double limit = t + 1e-6 * fabs(dt);
    int n = 0;
    while (p->next < tape->event_count && tape->events[p->next].t <= limit) {
        const dyn_tape_event *ev = &tape->events[p->next++];
        if (ev->key >= 0 && ev->key < DYN_ACT_COUNT)
            cmd->act[ev->key] = ev->value;
        n++;
    }
    return n;
}

/* ------------------------------------------------------------------------
 * Writer
 * ---------------------------------------------------------------------- */

/* The shortest decimal that reads back as exactly v. */
static void format_number(double v, char *buf, size_t size)
{
    if (v == 0)
        v = 0; /* no "-0" */
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    /* Whole numbers below 1e17 without an exponent: 60, not 6e+01. */
    const char *e = strchr(buf, 'e');
    if (e) {
        int exp10 = atoi(e + 1);
        if (exp10 >= 0 && exp10 < 17)
            snprintf(buf, size, "%.*g", exp10 + 1, v);
    }
}

/* A time stamp: the shortest decimal within 4 ulps of t. A step's time is
 * n dt in floating point (351 * 0.01 = 3.5100000000000002); the decimal
 * 3.51 is 1 ulp away, and the player matches stamps to steps within a
 * millionth of a step, so it reads back as the same step. */
static void format_time(double t, char *buf, size_t size)
{
    const double tol = 4 * DBL_EPSILON * fabs(t);
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, t);
        if (fabs(strtod(buf, NULL) - t) <= tol && !strchr(buf, 'e'))
            return;
    }
    format_number(t, buf, size);
}

/* An angle in radians as the shortest decimal of degrees that the parser
 * turns back into exactly the same radians (when one exists). */
static void format_degrees(double rad, char *buf, size_t size)
{
    double deg = rad / DEG;
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, deg);
        if (strtod(buf, NULL) * DEG == rad) {
            /* 60, not 6e+01, when that reads back the same. */
            const char *e = strchr(buf, 'e');
            int exp10 = e ? atoi(e + 1) : -1;
            if (exp10 >= 0 && exp10 < 17) {
                char plain[40];
                snprintf(plain, sizeof plain, "%.*g", exp10 + 1, deg);
                if (strtod(plain, NULL) * DEG == rad)
                    snprintf(buf, size, "%s", plain);
            }
            return;
        }
    }
    format_number(deg, buf, size);
}

/* key=value with the value in file units: degrees when `angle`, else as is. */
static int put_pair(FILE *f, const char *key, double v, int angle)
{
    char num[40];
    if (angle)
        format_degrees(v, num, sizeof num);
    else
        format_number(v, num, sizeof num);
    return fprintf(f, " %s=%s", key, num) < 0 ? -1 : 0;
}

/* An angle (rad) as the parser reads back what format_degrees writes. */
static double degrees_as_read(double rad)
{
    char num[40];
    format_degrees(rad, num, sizeof num);
    return strtod(num, NULL) * DEG;
}

/* `init key=value ...` for state s, and its newline. */
static int write_init_line(FILE *f, const dyn_state *init)
{
    double phi, theta, psi;
    dyn_state_euler(init, &phi, &theta, &psi);
    /* Values in SI (radians); put_pair writes angles in degrees. */
    double v[K_COUNT] = {0};
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        v[a] = init->act[a];
    v[K_X] = init->pos[0];
    v[K_Y] = init->pos[1];
    v[K_Z] = init->pos[2];
    v[K_PHI] = phi;
    v[K_THETA] = theta;
    v[K_PSI] = psi;
    for (int i = 0; i < 6; i++)
        v[K_U + i] = init->nu[i];
    /* The Euler angles as written may read back as another quaternion (a
     * state met mid-flight): then the quaternion's own bits too, so that
     * the replay starts from the very attitude recorded. */
    dyn_state back = *init;
    dyn_state_set_euler(&back, degrees_as_read(phi), degrees_as_read(theta),
                        degrees_as_read(psi));
    const int exact = memcmp(back.quat, init->quat, sizeof back.quat) == 0;
    for (int i = 0; i < 4 && !exact; i++)
        v[K_QW + i] = init->quat[i];
    /* The state first, then the actuators, as interfaces.md lists them. */
    static const int order[] = {K_X,      K_Y,     K_Z,        K_PHI,      K_THETA, K_PSI,
                                K_QW,     K_QX,    K_QY,       K_QZ,       K_U,     K_V,
                                K_W,      K_P,     K_Q,        K_R,        K_RUDDER, K_STERN,
                                K_BOW_PORT, K_BOW_STBD, K_RPM};
    int bad = fputs("init", f) < 0;
    for (size_t i = 0; i < sizeof order / sizeof order[0]; i++)
        if (v[order[i]] != 0 || (order[i] >= K_QW && !exact))
            bad |= put_pair(f, key_names[order[i]], v[order[i]], key_is_angle(order[i]));
    bad |= fputs("\n", f) < 0;
    return bad;
}

/* One write and read of the init line. */
static int init_read_back(const dyn_state *s, dyn_state *out)
{
    char buf[1024];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    if (!f)
        return -1;
    const int bad = write_init_line(f, s);
    const long len = ftell(f);
    if (fclose(f) != 0 || bad || len <= 0 || (size_t)len >= sizeof buf)
        return -1;
    dyn_tape t;
    dyn_error err;
    if (dyn_tape_parse(buf, (size_t)len, "(init line)", &t, &err) != 0)
        return -1;
    *out = t.init;
    dyn_tape_free(&t);
    return 0;
}

int dyn_tape_init_as_read(const dyn_state *s, dyn_state *out)
{
    /* Each angle read back is read back as itself (format_degrees finds
     * its decimal) and the attitude is exact (qw qx qy qz when the Euler
     * angles are not): once, and a second read to be sure. */
    dyn_state cur = *s;
    for (int i = 0; i < 16; i++) {
        dyn_state next;
        if (init_read_back(&cur, &next) != 0)
            return -1;
        if (memcmp(&next, &cur, sizeof cur) == 0) {
            *out = cur;
            return 0;
        }
        cur = next;
    }
    *out = cur;
    return 1;
}

int dyn_tape_writer_open(dyn_tape_writer *w, const char *path, const char *vehicle_name,
                         const dyn_state *init, dyn_error *err)
{
    memset(w, 0, sizeof *w);
    if (fio_open(&w->out, path) != 0) {
        verr(err, path, 0, "cannot create: %s", strerror(errno));
        return -1;
    }
    FILE *f = w->out.f;
    int bad = 0;
    bad |= fprintf(f, "# auvsim tape 1\n# vehicle: %s\n# recorded by auvsim %s\n",
                   vehicle_name && vehicle_name[0] ? vehicle_name : "(unnamed)",
                   AUVSIM_VERSION) < 0;
    bad |= write_init_line(f, init);
    bad |= fflush(f) != 0;
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        w->last_cmd[a] = init->act[a];
    w->last_t = 0;
    if (bad) {
        verr(err, path, 0, "write error: %s", strerror(errno));
        fio_abort(&w->out);
        return -1;
    }
    return 0;
}

int dyn_tape_writer_command(dyn_tape_writer *w, double t, const dyn_command *cmd)
{
    FILE *f = w->out.f;
    if (!f || !isfinite(t))
        return -1;
    int changed = 0;
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        changed |= isfinite(cmd->act[a]) && cmd->act[a] != w->last_cmd[a];
    if (!changed)
        return 0;
    if (t < w->last_t)
        t = w->last_t; /* a tape's times never decrease */
    char num[40];
    format_time(t, num, sizeof num);
    int bad = fputs(num, f) < 0;
    for (int a = 0; a < DYN_ACT_COUNT; a++) {
        if (cmd->act[a] == w->last_cmd[a] || !isfinite(cmd->act[a]))
            continue;
        bad |= put_pair(f, key_names[a], cmd->act[a], key_is_angle(a));
        w->last_cmd[a] = cmd->act[a];
    }
    bad |= fputs("\n", f) < 0;
    bad |= fflush(f) != 0;
    w->last_t = t;
    return bad ? -1 : 0;
}

int dyn_tape_writer_fault(dyn_tape_writer *w, double t, int kind, double value)
{
    FILE *f = w->out.f;
    if (!f || !isfinite(t) || kind < 0 || kind >= DYN_FAULT_KIND_COUNT)
        return -1;
    if (t < w->last_t)
        t = w->last_t;
    char num[40];
    format_time(t, num, sizeof num);
    int bad = fprintf(f, "%s fault kind=%s", num, dyn_fault_kind_name(kind)) < 0;
    const int takes = dyn_fault_kind_takes(kind);
    if (takes == DYN_FAULT_TAKES_ANGLE)
        bad |= put_pair(f, "angle", value, 1);
    else if (takes == DYN_FAULT_TAKES_FRACTION)
        bad |= put_pair(f, "fraction", value, 0);
    bad |= fputs("\n", f) < 0;
    bad |= fflush(f) != 0;
    w->last_t = t;
    return bad ? -1 : 0;
}

int dyn_tape_writer_sensor_fault(dyn_tape_writer *w, double t, int kind, double value)
{
    FILE *f = w->out.f;
    if (!f || !isfinite(t) || kind < 0 || kind >= DYN_SENSOR_FAULT_COUNT || !isfinite(value))
        return -1;
    if (t < w->last_t)
        t = w->last_t;
    char num[40];
    format_time(t, num, sizeof num);
    int bad = fprintf(f, "%s sensor_fault kind=%s", num, dyn_sensor_fault_name(kind)) < 0;
    if (dyn_sensor_fault_takes_rate(kind))
        bad |= put_pair(f, "rate", value, strcmp(dyn_sensor_fault_name(kind), "compass_drift") == 0);
    bad |= fputs("\n", f) < 0;
    bad |= fflush(f) != 0;
    w->last_t = t;
    return bad ? -1 : 0;
}

int dyn_tape_writer_close(dyn_tape_writer *w, double end_t)
{
    if (!w->out.f)
        return -1;
    if (!(end_t >= w->last_t))
        end_t = w->last_t;
    char num[40];
    format_time(end_t, num, sizeof num);
    if (fprintf(w->out.f, "end %s\n", num) < 0) {
        fio_abort(&w->out);
        return -1;
    }
    return fio_commit(&w->out); /* into place only when whole */
}
