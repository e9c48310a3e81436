/* SPDX-License-Identifier: MIT
 * The stress campaign's table, shard files and merge: see stress.h. */
#include "fio.h"
#include "stress.h"

#include <json.h>

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const viol_names[STRESS_V_COUNT] = {
    "below the floor", "outside a wall", "above the surface", "non-finite (frozen)",
    "energy growth"};
static const char *const viol_keys[STRESS_V_COUNT] = {"floor", "wall", "surface", "nonfinite",
                                                      "energy"};

const char *stress_violation_name(int kind)
{
    return kind >= 0 && kind < STRESS_V_COUNT ? viol_names[kind] : "?";
}

void stress_result_free(stress_result *r)
{
    free(r->list);
    r->list = NULL;
    r->list_count = r->list_cap = 0;
}

int stress_result_add_violation(stress_result *r, const stress_violation *v)
{
    if (r->list_count == r->list_cap) {
        long cap = r->list_cap ? 2 * r->list_cap : 64;
        stress_violation *n = realloc(r->list, (size_t)cap * sizeof *n);
        if (!n)
            return -1;
        r->list = n;
        r->list_cap = cap;
    }
    r->list[r->list_count++] = *v;
    return 0;
}

void stress_shard_range(long vehicles, int k, int n, long *first, long *count)
{
    const long lo = (long)((long long)vehicles * (k - 1) / n);
    const long hi = (long)((long long)vehicles * k / n);
    *first = lo;
    *count = hi - lo;
}

static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t stress_vehicle_digest(long index, const dyn_state *s)
{
    /* Mixed with the index so that two vehicles' states swapped change the
     * sum; a sum so that shards add up in any order. */
    return mix64(dyn_state_hash(s, 0) ^ mix64((uint64_t)index + 0x9e3779b97f4a7c15ULL));
}

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ULL;
    }
    return h;
}

uint64_t stress_vehicle_hash(const dyn_vehicle *v)
{
    uint64_t h = 1469598103934665603ULL;
    h = fnv(h, v->p, sizeof v->p);
    h = fnv(h, &v->station_count, sizeof v->station_count);
    const size_t n = (size_t)v->station_count * sizeof(double);
    h = fnv(h, v->station_x, n);
    h = fnv(h, v->station_h, n);
    h = fnv(h, v->station_b, n);
    return fnv(h, v->name, strnlen(v->name, sizeof v->name));
}

static int default_tolerances(const stress_campaign *c);

/* The shortest decimal that reads back to the same double (a command line
 * that reproduces the run exactly, and reads as the user typed it). */
static const char *shortest(char *buf, size_t size, double d)
{
    const int plain = fabs(d) >= 1e-4 && fabs(d) < 1e16; /* written without an exponent */
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, d);
        if (strtod(buf, NULL) == d && !(plain && strchr(buf, 'e')))
            break;
    }
    return buf;
}

static void campaign_flags(char *buf, size_t size, const stress_campaign *c)
{
    char d1[32], d2[32];
    int n = snprintf(buf, size, "--vehicles %ld --seconds %s --seed %ld --world %s", c->vehicles,
                     shortest(d1, sizeof d1, c->seconds), c->seed, c->world);
    if (c->passes > 1 && n >= 0 && (size_t)n < size)
        n += snprintf(buf + n, size - (size_t)n, " --dt %s", shortest(d2, sizeof d2, c->dt[1]));
    if (!default_tolerances(c) && n >= 0 && (size_t)n < size)
        n += snprintf(buf + n, size - (size_t)n, " --tolerance %s",
                      shortest(d2, sizeof d2, c->tol_floor));
    if (c->missions && n >= 0 && (size_t)n < size)
        n += snprintf(buf + n, size - (size_t)n, " --missions");
    if (c->vehicle_file[0] && n >= 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n, " --vehicle %s", c->vehicle_file);
}

void stress_reproduce_command(char *buf, size_t size, const stress_campaign *c, long vehicle)
{
    char flags[1200];
    campaign_flags(flags, sizeof flags, c);
    snprintf(buf, size, "auvsim stress %s --only %ld", flags, vehicle);
}

static int default_tolerances(const stress_campaign *c)
{
    return c->tol_floor == TOL_FLOOR && c->tol_wall == TOL_WALL;
}

static void sum_passes(const stress_result *r, stress_pass *all)
{
    memset(all, 0, sizeof *all);
    for (int k = 0; k < r->c.passes; k++) {
        const stress_pass *p = &r->pass[k];
        for (int m = 0; m < DYN_MAT_COUNT; m++)
            all->contacts[m] += p->contacts[m];
        for (int q = 0; q < STRESS_V_COUNT; q++) {
            all->v[q].count += p->v[q].count;
            all->v[q].vehicles += p->v[q].vehicles;
            if (p->v[q].worst > all->v[q].worst)
                all->v[q].worst = p->v[q].worst;
        }
        all->vehicle_s += p->vehicle_s;
        all->clipped += p->clipped;
        all->digest = all->digest * 1099511628211ULL ^ p->digest;
    }
}

void stress_print_table(FILE *f, const stress_result *r, long only)
{
    const stress_campaign *c = &r->c;
    fprintf(f, "auvsim stress: world %s, %ld vehicles x %g s, seed %ld, rk4, freeboard %.3f m%s\n",
            c->world, c->vehicles, c->seconds, c->seed, c->freeboard,
            c->missions ? ", flying seeded missions under their autopilots" : "");
    if (only >= 0)
        fprintf(f, "vehicle %ld alone (of the campaign's %ld)\n", only, c->vehicles);
    else if (r->shard_n > 1)
        fprintf(f, "shard %d of %d: vehicles %ld to %ld\n", r->shard_k, r->shard_n, r->first,
                r->first + r->count - 1);
    fprintf(f, "%-5s %-8s %14s %12s %9s %16s  %s\n", "pass", "dt", "vehicle-hours", "steps",
            "wall s", "vehicle-steps/s", "execution");
    for (int k = 0; k < c->passes; k++) {
        const stress_pass *p = &r->pass[k];
        fprintf(f, "%-5d %-8g %14.3f %12ld %9.2f %16.0f  %s, %d thread%s\n", k + 1, c->dt[k],
                p->vehicle_s / 3600, p->steps, p->wall_s,
                p->wall_s > 0 ? (double)p->steps / p->wall_s : 0, p->mode, p->threads,
                p->threads == 1 ? "" : "s");
    }
    if (c->dt[0] == 0.1)
        fprintf(f, "(the first pass's step is both the largest this world allows and the "
                   "thesis's 0.1 s)\n");
    stress_pass all;
    sum_passes(r, &all);
    fprintf(f, "vehicle-hours simulated: %.3f\n", all.vehicle_s / 3600);
    fprintf(f, "contacts by material:");
    for (int m = 0; m < DYN_MAT_COUNT; m++)
        fprintf(f, " %s %ld%s", dyn_material_name((dyn_material)m), all.contacts[m],
                m + 1 < DYN_MAT_COUNT ? "," : "\n");
    fprintf(f, "clipped commands: %ld\n", all.clipped);
    fprintf(f, "%-22s %10s %9s %10s  %s\n", "violation", "samples", "vehicles", "worst",
            "tolerance");
    char tol[STRESS_V_COUNT][64];
    if (default_tolerances(c))
        snprintf(tol[STRESS_V_FLOOR], sizeof tol[0], "%g m (silt %g m)", c->tol_floor,
                 TOL_FLOOR_SILT);
    else
        snprintf(tol[STRESS_V_FLOOR], sizeof tol[0], "%g m (silt too)", c->tol_floor);
    snprintf(tol[STRESS_V_WALL], sizeof tol[0], "%g m", c->tol_wall);
    snprintf(tol[STRESS_V_SURFACE], sizeof tol[0], "freeboard + 0.05 m");
    snprintf(tol[STRESS_V_NONFINITE], sizeof tol[0], "none");
    snprintf(tol[STRESS_V_ENERGY], sizeof tol[0], "5 %% of kinetic + 50 J (coasting)");
    long total = 0;
    for (int q = 0; q < STRESS_V_COUNT; q++) {
        fprintf(f, "%-22s %10ld %9ld %10.4f  %s\n", viol_names[q], all.v[q].count,
                all.v[q].vehicles, all.v[q].worst, tol[q]);
        total += all.v[q].count;
    }
    fprintf(f, "state digest: %016" PRIx64 "\n", all.digest);
    if (r->list_count > 0) {
        fprintf(f, "violating vehicles (%ld, by pass and vehicle; each reproduced alone by the "
                   "command after it):\n",
                r->list_count);
        for (long i = 0; i < r->list_count && i < STRESS_LIST_MAX; i++) {
            const stress_violation *v = &r->list[i];
            char cmd[1400];
            stress_reproduce_command(cmd, sizeof cmd, c, v->vehicle);
            fprintf(f, "  pass %d vehicle %ld seed %ld: %s from t = %g s, %ld samples, worst "
                       "%.4f\n    %s\n",
                    v->pass, v->vehicle, c->seed, viol_names[v->kind], v->t_first, v->samples,
                    v->worst, cmd);
        }
        if (r->list_count > STRESS_LIST_MAX)
            fprintf(f, "  ... and %ld more (all of them in the --out file)\n",
                    r->list_count - STRESS_LIST_MAX);
    }
    char flags[1200];
    campaign_flags(flags, sizeof flags, c);
    fprintf(f, "command: auvsim stress %s\n", flags);
    fprintf(f, "result: %s (%ld violating samples)\n", total ? "FAIL" : "PASS", total);
}

/* ------------------------------------------------------------ JSON */

static json_object *jdouble(double d)
{
    char s[40];
    snprintf(s, sizeof s, "%.17g", d); /* reads back to the same double */
    return json_object_new_double_s(d, s);
}

static json_object *jhex(uint64_t h)
{
    char s[24];
    snprintf(s, sizeof s, "%016" PRIx64, h);
    return json_object_new_string(s);
}

static json_object *pass_json(const stress_pass *p, double dt)
{
    json_object *o = json_object_new_object();
    json_object_object_add(o, "dt", jdouble(dt));
    json_object_object_add(o, "vehicle_s", jdouble(p->vehicle_s));
    json_object_object_add(o, "steps", json_object_new_int64(p->steps));
    json_object_object_add(o, "wall_s", jdouble(p->wall_s));
    json_object_object_add(o, "clipped", json_object_new_int64(p->clipped));
    json_object_object_add(o, "digest", jhex(p->digest));
    json_object_object_add(o, "mode", json_object_new_string(p->mode));
    json_object_object_add(o, "threads", json_object_new_int(p->threads));
    json_object *m = json_object_new_object();
    for (int k = 0; k < DYN_MAT_COUNT; k++)
        json_object_object_add(m, dyn_material_name((dyn_material)k),
                               json_object_new_int64(p->contacts[k]));
    json_object_object_add(o, "contacts", m);
    json_object *v = json_object_new_object();
    for (int q = 0; q < STRESS_V_COUNT; q++) {
        json_object *e = json_object_new_object();
        json_object_object_add(e, "samples", json_object_new_int64(p->v[q].count));
        json_object_object_add(e, "vehicles", json_object_new_int64(p->v[q].vehicles));
        json_object_object_add(e, "worst", jdouble(p->v[q].worst));
        json_object_object_add(v, viol_keys[q], e);
    }
    json_object_object_add(o, "violations", v);
    return o;
}

int stress_write_json(const char *path, const stress_result *r, char *msg, size_t size)
{
    const stress_campaign *c = &r->c;
    json_object *root = json_object_new_object();
    json_object_object_add(root, "format", json_object_new_string(STRESS_SHARD_FORMAT));
    json_object_object_add(root, "auvsim", json_object_new_string(AUVSIM_VERSION));
    json_object *jc = json_object_new_object();
    json_object_object_add(jc, "world", json_object_new_string(c->world));
    json_object_object_add(jc, "vehicle_file", json_object_new_string(c->vehicle_file));
    json_object_object_add(jc, "vehicle_hash", jhex(c->vehicle_hash));
    json_object_object_add(jc, "vehicles", json_object_new_int64(c->vehicles));
    json_object_object_add(jc, "seconds", jdouble(c->seconds));
    json_object_object_add(jc, "seed", json_object_new_int64(c->seed));
    json_object *dts = json_object_new_array();
    for (int k = 0; k < c->passes; k++)
        json_object_array_add(dts, jdouble(c->dt[k]));
    json_object_object_add(jc, "dt", dts);
    json_object_object_add(jc, "tolerance_floor", jdouble(c->tol_floor));
    json_object_object_add(jc, "tolerance_wall", jdouble(c->tol_wall));
    json_object_object_add(jc, "freeboard", jdouble(c->freeboard));
    json_object_object_add(jc, "missions", json_object_new_boolean(c->missions));
    json_object_object_add(root, "campaign", jc);
    json_object *js = json_object_new_object();
    json_object_object_add(js, "index", json_object_new_int(r->shard_k));
    json_object_object_add(js, "count", json_object_new_int(r->shard_n));
    json_object_object_add(js, "first_vehicle", json_object_new_int64(r->first));
    json_object_object_add(js, "vehicles", json_object_new_int64(r->count));
    json_object_object_add(root, "shard", js);
    json_object *jp = json_object_new_array();
    for (int k = 0; k < c->passes; k++)
        json_object_array_add(jp, pass_json(&r->pass[k], c->dt[k]));
    json_object_object_add(root, "passes", jp);
    json_object *jl = json_object_new_array();
    for (long i = 0; i < r->list_count; i++) {
        const stress_violation *v = &r->list[i];
        json_object *e = json_object_new_object();
        char cmd[1400];
        stress_reproduce_command(cmd, sizeof cmd, c, v->vehicle);
        json_object_object_add(e, "pass", json_object_new_int(v->pass));
        json_object_object_add(e, "vehicle", json_object_new_int64(v->vehicle));
        json_object_object_add(e, "seed", json_object_new_int64(c->seed));
        json_object_object_add(e, "kind", json_object_new_string(viol_keys[v->kind]));
        json_object_object_add(e, "t_first", jdouble(v->t_first));
        json_object_object_add(e, "worst", jdouble(v->worst));
        json_object_object_add(e, "samples", json_object_new_int64(v->samples));
        json_object_object_add(e, "reproduce", json_object_new_string(cmd));
        json_object_array_add(jl, e);
    }
    json_object_object_add(root, "violations", jl);

    const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY |
                                                                JSON_C_TO_STRING_NOSLASHESCAPE);
    fio_file out;
    int bad = fio_open(&out, path) != 0;
    if (!bad && (fputs(text, out.f) < 0 || fputc('\n', out.f) == EOF)) {
        const int e = errno;
        fio_abort(&out);
        errno = e;
        bad = 1;
    }
    bad = bad || fio_commit(&out) != 0;
    json_object_put(root);
    if (bad) {
        snprintf(msg, size, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

/* Typed lookups: each sets *ok = 0 (and msg) on a missing or mistyped key. */
typedef struct jreader {
    const char *path;
    char *msg;
    size_t size;
    int ok;
} jreader;

static json_object *jget(jreader *jr, json_object *o, const char *key, json_type t)
{
    json_object *v = NULL;
    if (!jr->ok)
        return NULL;
    if (!o || !json_object_object_get_ex(o, key, &v) || !json_object_is_type(v, t)) {
        /* An integer where a number is asked for is a number. */
        if (v && t == json_type_double && json_object_is_type(v, json_type_int))
            return v;
        snprintf(jr->msg, jr->size, "%s: \"%s\" missing or not a%s %s", jr->path, key,
                 t == json_type_int || t == json_type_array || t == json_type_object ? "n" : "",
                 json_type_to_name(t));
        jr->ok = 0;
        return NULL;
    }
    return v;
}

static double jr_double(jreader *jr, json_object *o, const char *key)
{
    json_object *v = jget(jr, o, key, json_type_double);
    return v ? json_object_get_double(v) : 0;
}

static long jr_long(jreader *jr, json_object *o, const char *key)
{
    json_object *v = jget(jr, o, key, json_type_int);
    return v ? (long)json_object_get_int64(v) : 0;
}

static const char *jr_string(jreader *jr, json_object *o, const char *key)
{
    json_object *v = jget(jr, o, key, json_type_string);
    return v ? json_object_get_string(v) : "";
}

static uint64_t jr_hex(jreader *jr, json_object *o, const char *key)
{
    const char *s = jr_string(jr, o, key);
    if (!jr->ok)
        return 0;
    char *end;
    errno = 0;
    unsigned long long h = strtoull(s, &end, 16);
    if (*s == '\0' || *end != '\0' || errno) {
        snprintf(jr->msg, jr->size, "%s: \"%s\" is not a hexadecimal digest", jr->path, key);
        jr->ok = 0;
    }
    return (uint64_t)h;
}

static void copy_string(jreader *jr, char *dst, size_t n, const char *src, const char *key)
{
    if (jr->ok && strlen(src) >= n) {
        snprintf(jr->msg, jr->size, "%s: \"%s\" is too long", jr->path, key);
        jr->ok = 0;
    }
    snprintf(dst, n, "%s", src);
}

static int kind_of(const char *key)
{
    for (int q = 0; q < STRESS_V_COUNT; q++)
        if (strcmp(key, viol_keys[q]) == 0)
            return q;
    return -1;
}

static void read_pass(jreader *jr, json_object *o, stress_pass *p, double *dt)
{
    *dt = jr_double(jr, o, "dt");
    p->vehicle_s = jr_double(jr, o, "vehicle_s");
    p->steps = jr_long(jr, o, "steps");
    p->wall_s = jr_double(jr, o, "wall_s");
    p->clipped = jr_long(jr, o, "clipped");
    p->digest = jr_hex(jr, o, "digest");
    copy_string(jr, p->mode, sizeof p->mode, jr_string(jr, o, "mode"), "mode");
    p->threads = (int)jr_long(jr, o, "threads");
    json_object *m = jget(jr, o, "contacts", json_type_object);
    for (int k = 0; k < DYN_MAT_COUNT && jr->ok; k++)
        p->contacts[k] = jr_long(jr, m, dyn_material_name((dyn_material)k));
    json_object *v = jget(jr, o, "violations", json_type_object);
    for (int q = 0; q < STRESS_V_COUNT && jr->ok; q++) {
        json_object *e = jget(jr, v, viol_keys[q], json_type_object);
        p->v[q].count = jr_long(jr, e, "samples");
        p->v[q].vehicles = jr_long(jr, e, "vehicles");
        p->v[q].worst = jr_double(jr, e, "worst");
    }
}

int stress_read_json(const char *path, stress_result *r, char *msg, size_t size)
{
    memset(r, 0, sizeof *r);
    json_object *root = json_object_from_file(path);
    if (!root) {
        snprintf(msg, size, "%s: not a readable JSON file (%s)", path, json_util_get_last_err());
        /* json-c's message ends with a newline: one line only. */
        for (char *p = msg; *p; p++)
            if (*p == '\n' || *p == '\r')
                *p = ' ';
        return -1;
    }
    jreader jr = {path, msg, size, 1};
    const char *format = jr_string(&jr, root, "format");
    if (jr.ok && strcmp(format, STRESS_SHARD_FORMAT) != 0) {
        snprintf(msg, size, "%s: format '%.60s' is not %s", path, format, STRESS_SHARD_FORMAT);
        jr.ok = 0;
    }
    const char *version = jr_string(&jr, root, "auvsim");
    if (jr.ok && strcmp(version, AUVSIM_VERSION) != 0) {
        snprintf(msg, size, "%s: written by auvsim %.40s, this is %s: run every shard with one "
                            "version",
                 path, version, AUVSIM_VERSION);
        jr.ok = 0;
    }
    stress_campaign *c = &r->c;
    json_object *jc = jget(&jr, root, "campaign", json_type_object);
    copy_string(&jr, c->world, sizeof c->world, jr_string(&jr, jc, "world"), "world");
    copy_string(&jr, c->vehicle_file, sizeof c->vehicle_file, jr_string(&jr, jc, "vehicle_file"),
                "vehicle_file");
    c->vehicle_hash = jr_hex(&jr, jc, "vehicle_hash");
    c->vehicles = jr_long(&jr, jc, "vehicles");
    c->seconds = jr_double(&jr, jc, "seconds");
    c->seed = jr_long(&jr, jc, "seed");
    c->tol_floor = jr_double(&jr, jc, "tolerance_floor");
    c->tol_wall = jr_double(&jr, jc, "tolerance_wall");
    c->freeboard = jr_double(&jr, jc, "freeboard");
    json_object *jm = NULL; /* absent in shards written before --missions: off */
    c->missions = jc && json_object_object_get_ex(jc, "missions", &jm) ? json_object_get_boolean(jm) : 0;
    json_object *dts = jget(&jr, jc, "dt", json_type_array);
    json_object *js = jget(&jr, root, "shard", json_type_object);
    r->shard_k = (int)jr_long(&jr, js, "index");
    r->shard_n = (int)jr_long(&jr, js, "count");
    r->first = jr_long(&jr, js, "first_vehicle");
    r->count = jr_long(&jr, js, "vehicles");
    json_object *jp = jget(&jr, root, "passes", json_type_array);
    if (jr.ok) {
        const size_t n = json_object_array_length(dts);
        if (n < 1 || n > 2 || json_object_array_length(jp) != n) {
            snprintf(msg, size, "%s: \"dt\" and \"passes\" must both have 1 or 2 entries", path);
            jr.ok = 0;
        }
        c->passes = (int)n;
    }
    for (int k = 0; jr.ok && k < c->passes; k++) {
        json_object *d = json_object_array_get_idx(dts, (size_t)k);
        c->dt[k] = json_object_get_double(d);
        double pdt;
        read_pass(&jr, json_object_array_get_idx(jp, (size_t)k), &r->pass[k], &pdt);
        if (jr.ok && pdt != c->dt[k]) {
            snprintf(msg, size, "%s: pass %d's dt differs from the campaign's", path, k + 1);
            jr.ok = 0;
        }
    }
    if (jr.ok && (c->vehicles < 1 || r->shard_n < 1 || r->shard_k < 1 ||
                  r->shard_k > r->shard_n || r->shard_n > c->vehicles)) {
        snprintf(msg, size, "%s: shard %d of %d of %ld vehicles is not a shard", path, r->shard_k,
                 r->shard_n, c->vehicles);
        jr.ok = 0;
    }
    if (jr.ok) {
        long first, count;
        stress_shard_range(c->vehicles, r->shard_k, r->shard_n, &first, &count);
        if (first != r->first || count != r->count) {
            snprintf(msg, size, "%s: shard %d of %d should hold vehicles %ld to %ld, not %ld to %ld",
                     path, r->shard_k, r->shard_n, first, first + count - 1, r->first,
                     r->first + r->count - 1);
            jr.ok = 0;
        }
    }
    json_object *jl = jget(&jr, root, "violations", json_type_array);
    const size_t nl = jr.ok ? json_object_array_length(jl) : 0;
    for (size_t i = 0; jr.ok && i < nl; i++) {
        json_object *e = json_object_array_get_idx(jl, i);
        stress_violation v;
        v.pass = (int)jr_long(&jr, e, "pass");
        v.vehicle = jr_long(&jr, e, "vehicle");
        v.kind = kind_of(jr_string(&jr, e, "kind"));
        v.t_first = jr_double(&jr, e, "t_first");
        v.worst = jr_double(&jr, e, "worst");
        v.samples = jr_long(&jr, e, "samples");
        if (jr.ok && (v.kind < 0 || v.pass < 1 || v.pass > c->passes || v.vehicle < r->first ||
                      v.vehicle >= r->first + r->count)) {
            snprintf(msg, size, "%s: violation %zu names no pass, kind or vehicle of this shard",
                     path, i + 1);
            jr.ok = 0;
        }
        if (jr.ok && stress_result_add_violation(r, &v) != 0) {
            snprintf(msg, size, "%s: out of memory", path);
            jr.ok = 0;
        }
    }
    json_object_put(root);
    if (!jr.ok)
        stress_result_free(r);
    return jr.ok ? 0 : -1;
}

static int campaign_equal(const stress_campaign *a, const stress_campaign *b)
{
    if (strcmp(a->world, b->world) || strcmp(a->vehicle_file, b->vehicle_file) ||
        a->vehicle_hash != b->vehicle_hash || a->vehicles != b->vehicles ||
        a->seconds != b->seconds || a->seed != b->seed || a->passes != b->passes ||
        a->tol_floor != b->tol_floor || a->tol_wall != b->tol_wall ||
        a->freeboard != b->freeboard || a->missions != b->missions)
        return 0;
    for (int k = 0; k < a->passes; k++)
        if (a->dt[k] != b->dt[k])
            return 0;
    return 1;
}

static int by_pass_vehicle_kind(const void *pa, const void *pb)
{
    const stress_violation *a = pa, *b = pb;
    if (a->pass != b->pass)
        return a->pass < b->pass ? -1 : 1;
    if (a->vehicle != b->vehicle)
        return a->vehicle < b->vehicle ? -1 : 1;
    return (a->kind > b->kind) - (a->kind < b->kind);
}

int stress_merge(const char *const *paths, int npaths, stress_result *out, char *msg,
                 size_t size)
{
    memset(out, 0, sizeof *out);
    int *seen = NULL;
    int n = 0;
    for (int i = 0; i < npaths; i++) {
        stress_result r;
        if (stress_read_json(paths[i], &r, msg, size) != 0)
            goto fail;
        if (i == 0) {
            out->c = r.c;
            n = r.shard_n;
            seen = calloc((size_t)n + 1, sizeof *seen);
            if (!seen) {
                snprintf(msg, size, "%s: out of memory", paths[i]);
                stress_result_free(&r);
                goto fail;
            }
            out->shard_k = 1;
            out->shard_n = 1;
            out->first = 0;
            out->count = r.c.vehicles;
            for (int k = 0; k < r.c.passes; k++) {
                snprintf(out->pass[k].mode, sizeof out->pass[k].mode, "merged from %d shards", n);
                out->pass[k].threads = 0;
            }
        } else if (!campaign_equal(&r.c, &out->c) || r.shard_n != n) {
            snprintf(msg, size, "%s: another campaign than %s (world, vehicle, vehicles, seconds, "
                                "seed, dt, tolerances or shard count differ)",
                     paths[i], paths[0]);
            stress_result_free(&r);
            goto fail;
        }
        if (seen[r.shard_k]) {
            snprintf(msg, size, "%s: shard %d of %d again (also in %s)", paths[i], r.shard_k, n,
                     paths[seen[r.shard_k] - 1]);
            stress_result_free(&r);
            goto fail;
        }
        seen[r.shard_k] = i + 1;
        for (int k = 0; k < r.c.passes; k++) {
            stress_pass *o = &out->pass[k];
            const stress_pass *p = &r.pass[k];
            for (int m = 0; m < DYN_MAT_COUNT; m++)
                o->contacts[m] += p->contacts[m];
            for (int q = 0; q < STRESS_V_COUNT; q++) {
                o->v[q].count += p->v[q].count;
                o->v[q].vehicles += p->v[q].vehicles;
                if (p->v[q].worst > o->v[q].worst)
                    o->v[q].worst = p->v[q].worst;
            }
            o->vehicle_s += p->vehicle_s;
            o->steps += p->steps;
            o->wall_s += p->wall_s;
            o->clipped += p->clipped;
            o->digest += p->digest;
            o->threads += p->threads;
        }
        for (long j = 0; j < r.list_count; j++)
            if (stress_result_add_violation(out, &r.list[j]) != 0) {
                snprintf(msg, size, "%s: out of memory", paths[i]);
                stress_result_free(&r);
                goto fail;
            }
        stress_result_free(&r);
    }
    if (npaths == 0) {
        snprintf(msg, size, "stress merge: no shard files given");
        goto fail;
    }
    for (int k = 1; k <= n; k++)
        if (!seen[k]) {
            long first, count;
            stress_shard_range(out->c.vehicles, k, n, &first, &count);
            snprintf(msg, size, "auvsim stress merge: shard %d of %d (vehicles %ld to %ld) is "
                                "missing from the %d file%s given",
                     k, n, first, first + count - 1, npaths, npaths == 1 ? "" : "s");
            goto fail;
        }
    if (out->list_count > 1)
        qsort(out->list, (size_t)out->list_count, sizeof *out->list, by_pass_vehicle_kind);
    free(seen);
    return 0;
fail:
    free(seen);
    stress_result_free(out);
    return -1;
}
