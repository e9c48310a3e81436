/* SPDX-License-Identifier: MIT
 * Snapshots: the whole state of a sim (the step count, every vehicle's
 * integrated state and command) as bytes, for exact restarts.
 *
 * Layout (format 1), every number in the writing machine's byte order,
 * which the endian marker checks:
 *
 *   0   char[8]  "AUVSNAP\0"
 *   8   u32      format (AUV_SNAPSHOT_FORMAT)
 *   12  u32      0x01020304 (byte order)
 *   16  char[16] library version, NUL-padded
 *   32  u64      steps taken (t = steps dt)
 *   40  f64      dt
 *   48  i32      integrator
 *   52  i32      vehicle count
 *   56  u64      hash of the vehicle's parameters and stations
 *   64  u64      hash of the world (its name, current, surface, pool)
 *   72  count x (18 f64 state: pos, quat, nu, act; 5 f64 command)
 *   format 2 only (written when any vehicle has an actuator fault, so that
 *   a sim without faults writes the format-1 bytes it always did):
 *       count x (u32 kinds struck, u32 fins held, i32 faults struck,
 *                u32 0, 5 f64 hold, f64 rpm fraction)
 *   end u64      FNV-1a of every byte before it
 *
 * What the sim is made of (vehicle, world, dt, integrator, count) is not
 * restored but checked: a snapshot continues only the simulation it was
 * taken from, and says what differs otherwise. The library version is
 * checked too: another version may step differently, so its snapshot would
 * not restart exactly. */
#define _GNU_SOURCE
#include "auv_internal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAGIC "AUVSNAP"
#define ENDIAN_MARK 0x01020304u
#define HEADER_BYTES 72
#define VEHICLE_DOUBLES 23 /* 18 state + 5 command */
#define FAULT_BYTES (16 + 6 * sizeof(double)) /* format 2: per vehicle */
#define FORMAT_FAULTS 2
#define MAX_FILE_BYTES ((size_t)64 << 20)

_Static_assert(sizeof(dyn_state) == 18 * sizeof(double), "dyn_state layout changed: bump the "
                                                          "snapshot format");

static uint64_t fnv(const void *p, size_t n, uint64_t h)
{
    const unsigned char *b = p;
    if (h == 0)
        h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

static uint64_t vehicle_hash(const dyn_vehicle *v)
{
    uint64_t h = fnv(v->p, sizeof v->p, 0);
    h = fnv(&v->station_count, sizeof v->station_count, h);
    const size_t n = (size_t)v->station_count * sizeof(double);
    h = fnv(v->station_x, n, h);
    h = fnv(v->station_h, n, h);
    return fnv(v->station_b, n, h);
}

static uint64_t world_hash(const auv_sim *s)
{
    const dyn_env *e = &s->env;
    uint64_t h = fnv(s->world.name, strlen(s->world.name), 0);
    h = fnv(e->current, sizeof e->current, h);
    h = fnv(&e->surface, sizeof e->surface, h);
    h = fnv(&e->freeboard, sizeof e->freeboard, h);
    h = fnv(&e->pool, sizeof e->pool, h);
    h = fnv(e->pool_min, sizeof e->pool_min, h);
    h = fnv(e->pool_max, sizeof e->pool_max, h);
    h = fnv(&e->pool_floor, sizeof e->pool_floor, h);
    const int has_floor = e->floor != NULL;
    return fnv(&has_floor, sizeof has_floor, h);
}

size_t auv_sim_snapshot_size(const auv_sim *sim)
{
    if (!sim)
        return 0;
    return HEADER_BYTES + (size_t)sim->count * VEHICLE_DOUBLES * sizeof(double) +
           (auv_faults_any(sim) ? (size_t)sim->count * FAULT_BYTES : 0) + sizeof(uint64_t);
}

/* Format 2's faults of one vehicle. */
static unsigned char *put_faults(unsigned char *p, const dyn_faults *f)
{
    const uint32_t struck = f->struck, held = f->held, zero = 0;
    const int32_t count = f->count;
    memcpy(p, &struck, 4);
    memcpy(p + 4, &held, 4);
    memcpy(p + 8, &count, 4);
    memcpy(p + 12, &zero, 4);
    memcpy(p + 16, f->hold, 5 * sizeof(double));
    memcpy(p + 16 + 5 * sizeof(double), &f->rpm_fraction, sizeof(double));
    return p + FAULT_BYTES;
}

static const unsigned char *get_faults(const unsigned char *p, dyn_faults *f)
{
    uint32_t struck, held;
    int32_t count;
    dyn_faults_init(f);
    memcpy(&struck, p, 4);
    memcpy(&held, p + 4, 4);
    memcpy(&count, p + 8, 4);
    f->struck = struck;
    f->held = held;
    f->count = count;
    memcpy(f->hold, p + 16, 5 * sizeof(double));
    memcpy(&f->rpm_fraction, p + 16 + 5 * sizeof(double), sizeof(double));
    return p + FAULT_BYTES;
}

static unsigned char *put(unsigned char *p, const void *v, size_t n)
{
    memcpy(p, v, n);
    return p + n;
}

auv_status auv_sim_snapshot_save(const auv_sim *sim, void *buf, size_t size, size_t *written)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!buf)
        return auv_fail(sim, AUV_ERR_NULL, "auv_sim_snapshot_save: buf is NULL");
    const size_t need = auv_sim_snapshot_size(sim);
    if (size < need)
        return auv_fail(sim, AUV_ERR_SIZE,
                        "auv_sim_snapshot_save: buffer of %zu bytes, the snapshot needs %zu "
                        "(auv_sim_snapshot_size)",
                        size, need);
    if (sim->blown)
        return auv_fail(sim, AUV_ERR_BLOWN_UP,
                        "auv_sim_snapshot_save refused: the simulation blew up (%s): there is "
                        "no state worth restarting from",
                        sim->blown_msg);
    unsigned char *p = buf;
    char magic[8] = MAGIC;
    char version[16] = {0};
    snprintf(version, sizeof version, "%s", AUVSIM_VERSION);
    const bool faults = auv_faults_any(sim);
    const uint32_t format = faults ? FORMAT_FAULTS : AUV_SNAPSHOT_FORMAT, endian = ENDIAN_MARK;
    const int32_t integ = (int32_t)sim->integ, count = sim->count;
    const uint64_t vh = vehicle_hash(&sim->vehicle), wh = world_hash(sim);
    p = put(p, magic, sizeof magic);
    p = put(p, &format, 4);
    p = put(p, &endian, 4);
    p = put(p, version, sizeof version);
    p = put(p, &sim->n, 8);
    p = put(p, &sim->dt, 8);
    p = put(p, &integ, 4);
    p = put(p, &count, 4);
    p = put(p, &vh, 8);
    p = put(p, &wh, 8);
    const dyn_state *st = eng_fleet_states(sim->fleet);
    const dyn_command *cm = eng_fleet_commands(sim->fleet);
    for (int i = 0; i < sim->count; i++) {
        p = put(p, &st[i], sizeof st[i]);
        p = put(p, cm[i].act, sizeof cm[i].act);
    }
    for (int i = 0; faults && i < sim->count; i++)
        p = put_faults(p, &sim->faults[i]);
    const uint64_t sum = fnv(buf, (size_t)(p - (unsigned char *)buf), 0);
    p = put(p, &sum, 8);
    if (written)
        *written = (size_t)(p - (unsigned char *)buf);
    return auv_ok(sim);
}

static const unsigned char *get(const unsigned char *p, void *v, size_t n)
{
    memcpy(v, p, n);
    return p + n;
}

/* The header's identity checks; the format's fields are read by the caller. */
static auv_status check_header(const auv_sim *sim, const unsigned char *b, size_t size)
{
    if (size < 16 || memcmp(b, MAGIC, 8) != 0)
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: not an auvsim snapshot (%zu bytes, no "
                        "AUVSNAP header)",
                        size);
    uint32_t format, endian;
    memcpy(&format, b + 8, 4);
    memcpy(&endian, b + 12, 4);
    if (endian != ENDIAN_MARK)
        return auv_fail(sim, AUV_ERR_SNAPSHOT_VERSION,
                        "auv_sim_snapshot_load: written on a machine of the other byte order");
    if (format != AUV_SNAPSHOT_FORMAT && format != FORMAT_FAULTS)
        return auv_fail(sim, AUV_ERR_SNAPSHOT_VERSION,
                        "auv_sim_snapshot_load: snapshot format %u, this library (auvsim %s) "
                        "reads formats %d and %d (with faults)",
                        format, AUVSIM_VERSION, AUV_SNAPSHOT_FORMAT, FORMAT_FAULTS);
    if (size < HEADER_BYTES)
        return auv_fail(sim, AUV_ERR_SNAPSHOT, "auv_sim_snapshot_load: truncated header "
                                               "(%zu bytes)", size);
    char version[17] = {0};
    memcpy(version, b + 16, 16);
    if (strcmp(version, AUVSIM_VERSION) != 0)
        return auv_fail(sim, AUV_ERR_SNAPSHOT_VERSION,
                        "auv_sim_snapshot_load: a snapshot of auvsim %.16s, this is auvsim %s: "
                        "another version may step differently, so it would not restart exactly",
                        version, AUVSIM_VERSION);
    return AUV_OK;
}

auv_status auv_sim_snapshot_load(auv_sim *sim, const void *buf, size_t size)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!buf)
        return auv_fail(sim, AUV_ERR_NULL, "auv_sim_snapshot_load: buf is NULL");
    const unsigned char *b = buf;
    auv_status st = check_header(sim, b, size);
    if (st != AUV_OK)
        return st;
    uint64_t n, vh, wh, sum;
    double dt;
    int32_t integ, count;
    const unsigned char *p = b + 32;
    p = get(p, &n, 8);
    p = get(p, &dt, 8);
    p = get(p, &integ, 4);
    p = get(p, &count, 4);
    p = get(p, &vh, 8);
    p = get(p, &wh, 8);
    if (count != sim->count)
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: a snapshot of %d vehicles, this sim has %d",
                        (int)count, sim->count);
    uint32_t format;
    memcpy(&format, b + 8, 4);
    const bool faults = format == FORMAT_FAULTS;
    const size_t need = HEADER_BYTES + (size_t)sim->count * VEHICLE_DOUBLES * sizeof(double) +
                        (faults ? (size_t)sim->count * FAULT_BYTES : 0) + sizeof(uint64_t);
    if (size != need)
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: %zu bytes, a snapshot of %d vehicles has %zu "
                        "(truncated or damaged)",
                        size, sim->count, need);
    memcpy(&sum, b + need - 8, 8);
    if (fnv(b, need - 8, 0) != sum)
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: checksum mismatch: the snapshot is damaged");
    if (dt != sim->dt || integ != (int32_t)sim->integ)
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: taken with dt %g s and %s, this sim steps dt %g "
                        "s with %s",
                        dt,
                        integ >= 0 && integ < DYN_INTEGRATOR_COUNT
                            ? dyn_integrator_name((dyn_integrator)integ)
                            : "an unknown integrator",
                        sim->dt, dyn_integrator_name(sim->integ));
    if (vh != vehicle_hash(&sim->vehicle))
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: taken with another vehicle (its parameters "
                        "differ from %s's)",
                        auv_sim_vehicle_name(sim));
    if (wh != world_hash(sim))
        return auv_fail(sim, AUV_ERR_SNAPSHOT,
                        "auv_sim_snapshot_load: taken in another world (or current) than this "
                        "sim's %s",
                        sim->world_label);
    dyn_state *states = malloc((size_t)count * sizeof *states);
    dyn_command *cmds = malloc((size_t)count * sizeof *cmds);
    if (!states || !cmds) {
        free(states);
        free(cmds);
        return auv_fail(sim, AUV_ERR_MEMORY, "auv_sim_snapshot_load: out of memory");
    }
    for (int i = 0; i < count; i++) {
        p = get(p, &states[i], sizeof states[i]);
        p = get(p, cmds[i].act, sizeof cmds[i].act);
    }
    /* Format 1 has no faults: a sim that had some is repaired. */
    dyn_faults *fl = NULL;
    if (faults || sim->faults) {
        fl = malloc((size_t)count * sizeof *fl);
        if (!fl) {
            free(states);
            free(cmds);
            return auv_fail(sim, AUV_ERR_MEMORY, "auv_sim_snapshot_load: out of memory");
        }
        for (int i = 0; i < count; i++) {
            if (faults)
                p = get_faults(p, &fl[i]);
            else
                dyn_faults_init(&fl[i]);
        }
    }
    if (sim->blown) {
        /* The fleet keeps its blown-up vehicles frozen for good: a new one. */
        auv_error err;
        st = auv_fleet_make(sim, states, cmds, &err);
        if (st != AUV_OK) {
            free(states);
            free(cmds);
            free(fl);
            return auv_fail(sim, st, "auv_sim_snapshot_load: %s", err.msg);
        }
    } else {
        memcpy(eng_fleet_states(sim->fleet), states, (size_t)count * sizeof *states);
        memcpy(eng_fleet_commands(sim->fleet), cmds, (size_t)count * sizeof *cmds);
    }
    free(states);
    free(cmds);
    if (fl) {
        free(sim->faults);
        sim->faults = fl;
    }
    sim->n = n;
    sim->blown = false;
    sim->blown_msg[0] = '\0';
    auv_pacing_reset(sim);
    return auv_ok(sim);
}

auv_status auv_sim_save(const auv_sim *sim, const char *path)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!path)
        return auv_fail(sim, AUV_ERR_NULL, "auv_sim_save: path is NULL");
    const size_t size = auv_sim_snapshot_size(sim);
    unsigned char *buf = malloc(size);
    if (!buf)
        return auv_fail(sim, AUV_ERR_MEMORY, "auv_sim_save: out of memory");
    size_t written = 0;
    auv_status st = auv_sim_snapshot_save(sim, buf, size, &written);
    if (st != AUV_OK) {
        free(buf);
        return st;
    }
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp) {
        free(buf);
        return auv_fail(sim, AUV_ERR_ARGUMENT, "auv_sim_save: path too long");
    }
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        free(buf);
        return auv_fail(sim, AUV_ERR_FILE, "%s: cannot write: %s", path, strerror(errno));
    }
    int bad = fwrite(buf, 1, written, f) != written;
    bad = fflush(f) != 0 || bad;
    bad = fsync(fileno(f)) != 0 || bad;
    const int saved_errno = errno;
    bad = fclose(f) != 0 || bad;
    free(buf);
    if (bad) {
        remove(tmp);
        return auv_fail(sim, AUV_ERR_FILE, "%s: write failed: %s", path, strerror(saved_errno));
    }
    if (rename(tmp, path) != 0) {
        const int e = errno;
        remove(tmp);
        return auv_fail(sim, AUV_ERR_FILE, "%s: cannot rename the snapshot into place: %s", path,
                        strerror(e));
    }
    return auv_ok(sim);
}

auv_status auv_sim_load(auv_sim *sim, const char *path)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!path)
        return auv_fail(sim, AUV_ERR_NULL, "auv_sim_load: path is NULL");
    FILE *f = fopen(path, "rb");
    if (!f)
        return auv_fail(sim, AUV_ERR_FILE, "%s: cannot open: %s", path, strerror(errno));
    /* Read at most one byte more than any snapshot may have, so that an
     * oversized file is refused without reading all of it. */
    size_t cap = 1 << 16, len = 0;
    unsigned char *buf = malloc(cap);
    while (buf) {
        if (len == cap) {
            if (cap > MAX_FILE_BYTES)
                break;
            unsigned char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        const size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    const int err = ferror(f);
    fclose(f);
    if (!buf)
        return auv_fail(sim, AUV_ERR_MEMORY, "%s: out of memory", path);
    if (err) {
        free(buf);
        return auv_fail(sim, AUV_ERR_FILE, "%s: read failed", path);
    }
    auv_status st = auv_sim_snapshot_load(sim, buf, len);
    free(buf);
    if (st != AUV_OK) {
        /* Put the file's name in front of the message. */
        char msg[AUV_MSG];
        snprintf(msg, sizeof msg, "%s", sim->err);
        auv_fail(sim, st, "%s: %s", path, msg);
    }
    return st;
}
