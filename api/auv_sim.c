/* SPDX-License-Identifier: MIT
 * The embedding API's simulation: a vehicle file and a world loaded as
 * `auvsim run` loads them, an engine fleet stepped by the caller, optional
 * pacing against the monotonic clock, states, commands, forces, contacts.
 *
 * Bit-identity with `auvsim run`: the CLI steps the same eng_fleet (through
 * eng_sim's dynamics thread) with commands applied before each step and
 * time t = n dt; the fleet gives the same bits in every mode, so a caller
 * that sets the same commands before the same steps gets the same states. */
#define _GNU_SOURCE
#include "auv_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

_Static_assert(AUV_COMMAND_LEN == DYN_ACT_COUNT, "auvsim.h and dyn.h disagree on actuators");
_Static_assert(AUV_AXES == DYN_AXIS_COUNT, "auvsim.h and dyn.h disagree on axes");
_Static_assert(AUV_PARTS == DYN_PART_COUNT, "auvsim.h and dyn.h disagree on force parts");
_Static_assert(sizeof(auv_state) == AUV_STATE_LEN * sizeof(double), "auv_state is not flat");
_Static_assert(DYN_KIN_CONTACTS == 4, "auvsim.h promises at most 4 kept contacts");

#define MAX_VEHICLES 100000
#define MAX_CATCH_UP 10 /* steps behind before a stall gives the time up */

const char *auv_version(void) { return AUVSIM_VERSION; }

const char *auv_status_name(auv_status status)
{
    static const char *const names[AUV_STATUS_COUNT] = {
        [AUV_OK] = "ok",
        [AUV_ERR_NULL] = "NULL argument",
        [AUV_ERR_SIZE] = "size mismatch",
        [AUV_ERR_ARGUMENT] = "bad argument",
        [AUV_ERR_NONFINITE] = "NaN or inf input",
        [AUV_ERR_FILE] = "file error",
        [AUV_ERR_PARSE] = "bad file content",
        [AUV_ERR_BLOWN_UP] = "simulation blew up",
        [AUV_ERR_SNAPSHOT_VERSION] = "snapshot of another version",
        [AUV_ERR_SNAPSHOT] = "snapshot damaged or of another simulation",
        [AUV_ERR_MEMORY] = "out of memory",
        [AUV_ERR_SYSTEM] = "system error",
    };
    if ((int)status < 0 || status >= AUV_STATUS_COUNT)
        return "unknown status";
    return names[status];
}

auv_status auv_fail(const auv_sim *sim, auv_status code, const char *fmt, ...)
{
    /* The message buffer is the one mutable part of a sim that const
     * getters may write (every sim is heap-allocated, never const). */
    auv_sim *s = (auv_sim *)sim;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->err, sizeof s->err, fmt, ap);
    va_end(ap);
    return code;
}

auv_status auv_ok(const auv_sim *sim)
{
    ((auv_sim *)sim)->err[0] = '\0';
    return AUV_OK;
}

auv_status auv_error_set(auv_error *err, auv_status code, const char *fmt, ...)
{
    if (!err)
        return code;
    err->code = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return code;
}

double auv_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ------------------------------------------------------------------------
 * Creation
 * ---------------------------------------------------------------------- */

auv_status auv_config_init(auv_config *cfg, size_t size)
{
    if (!cfg)
        return AUV_ERR_NULL;
    if (size != sizeof *cfg)
        return AUV_ERR_SIZE;
    memset(cfg, 0, sizeof *cfg);
    cfg->size = sizeof *cfg;
    cfg->count = 1;
    cfg->dt = 0.01;
    return AUV_OK;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static auv_status check_config(const auv_config *c, dyn_integrator *integ, auv_error *err)
{
    if (c->size != sizeof *c)
        return auv_error_set(err, AUV_ERR_SIZE,
                             "auv_config size %zu, this library's is %zu: call auv_config_init "
                             "with sizeof(auv_config) and rebuild against this auvsim.h",
                             c->size, sizeof *c);
    if (c->count < 1 || c->count > MAX_VEHICLES)
        return auv_error_set(err, AUV_ERR_ARGUMENT, "count %d: use 1 to %d vehicles", c->count,
                             MAX_VEHICLES);
    if (!(c->dt > 0) || c->dt > 1.0)
        return auv_error_set(err, AUV_ERR_ARGUMENT, "dt %g: must be in (0, 1] s", c->dt);
    *integ = DYN_RK4;
    if (c->integrator) {
        *integ = dyn_integrator_find(c->integrator);
        if (*integ == DYN_INTEGRATOR_COUNT)
            return auv_error_set(err, AUV_ERR_ARGUMENT,
                                 "unknown integrator '%s' (rk4, euler, modified-euler)",
                                 c->integrator);
    }
    if (!all_finite(c->current, 3))
        return auv_error_set(err, AUV_ERR_NONFINITE, "current (%g, %g, %g): not finite",
                             c->current[0], c->current[1], c->current[2]);
    if (c->workers < -1 || c->workers > 255)
        return auv_error_set(err, AUV_ERR_ARGUMENT,
                             "workers %d: 0 (serial), 1 to 255, or -1 (as the cores allow)",
                             c->workers);
    if (!(c->time_scale == 0 || (c->time_scale >= 0.01 && c->time_scale <= 1000)))
        return auv_error_set(err, AUV_ERR_ARGUMENT,
                             "time_scale %g: 0 (lockstep) or 0.01 to 1000 (1 = real time)",
                             c->time_scale);
    return AUV_OK;
}

/* The vehicle file (or the built-in one), with the names it leaves at their
 * defaults kept as a note, as `auvsim run` warns of them. */
static auv_status load_vehicle(auv_sim *s, const char *path, auv_error *err)
{
    dyn_error derr;
    if (!path) {
        if (dyn_vehicle_load_or_default(NULL, &s->vehicle, &derr) != 0)
            return auv_error_set(err, AUV_ERR_PARSE, "the built-in vehicle: %s", derr.msg);
        return AUV_OK;
    }
    dyn_vehicle_doc *doc = NULL;
    if (dyn_vehicle_load(path, &s->vehicle, &doc, &derr) != 0) {
        /* dyn_ says "path: cannot open" for a missing file, "path:line: ..." for content. */
        FILE *probe = fopen(path, "r");
        const auv_status code = probe ? AUV_ERR_PARSE : AUV_ERR_FILE;
        if (probe)
            fclose(probe);
        return auv_error_set(err, code, "%s", derr.msg);
    }
    char names[1500];
    const int n = dyn_vehicle_doc_defaulted(doc, names, sizeof names);
    if (n > 0)
        snprintf(s->notes, sizeof s->notes,
                 "%s: warning: %d name%s not in the file, left at %s default%s: %s", path, n,
                 n == 1 ? "" : "s", n == 1 ? "its" : "their", n == 1 ? "" : "s", names);
    dyn_vehicle_doc_free(doc);
    return AUV_OK;
}

static auv_status load_world(auv_sim *s, const auv_config *c, auv_error *err)
{
    char msg[600];
    const char *name = c->world ? c->world : "open";
    const int rc = wld_open(&s->world, name, &s->vehicle, NULL, msg, sizeof msg);
    if (rc != 0)
        return auv_error_set(err, rc == 2 ? AUV_ERR_ARGUMENT : AUV_ERR_FILE, "world: %s", msg);
    memcpy(s->world.env.current, c->current, sizeof c->current);
    s->env = s->world.env;
    snprintf(s->world_label, sizeof s->world_label, "%s", s->world.name);
    const double max_dt = dyn_env_max_dt(&s->env, s->integ);
    if (c->dt > max_dt * (1 + 1e-12)) {
        wld_close(&s->world);
        return auv_error_set(err, AUV_ERR_ARGUMENT,
                             "dt %g: the %s world's contacts need dt <= %g s with %s "
                             "(docs/constraints.md, \"No tunnelling\")",
                             c->dt, name, max_dt, dyn_integrator_name(s->integ));
    }
    return AUV_OK;
}

auv_status auv_fleet_make(auv_sim *sim, const dyn_state *states, const dyn_command *cmds,
                          auv_error *err)
{
    eng_error eerr;
    eng_fleet *f = eng_fleet_create(&sim->def, &eerr);
    if (!f)
        return auv_error_set(err, AUV_ERR_SYSTEM, "%s", eerr.msg);
    if (states)
        memcpy(eng_fleet_states(f), states, (size_t)sim->count * sizeof *states);
    if (cmds)
        memcpy(eng_fleet_commands(f), cmds, (size_t)sim->count * sizeof *cmds);
    eng_fleet_destroy(sim->fleet);
    sim->fleet = f;
    return AUV_OK;
}

void auv_pacing_reset(auv_sim *sim)
{
    sim->wall_ref = auv_now_s();
    sim->n_ref = sim->n;
}

auv_status auv_sim_create(const auv_config *cfg, auv_sim **out, auv_error *err)
{
    if (out)
        *out = NULL;
    if (!cfg || !out)
        return auv_error_set(err, AUV_ERR_NULL, "auv_sim_create: %s is NULL",
                             !cfg ? "cfg" : "out");
    dyn_integrator integ = DYN_RK4;
    auv_status st = check_config(cfg, &integ, err);
    if (st != AUV_OK)
        return st;
    auv_sim *s = calloc(1, sizeof *s);
    if (!s)
        return auv_error_set(err, AUV_ERR_MEMORY, "out of memory");
    s->count = cfg->count;
    s->dt = cfg->dt;
    s->integ = integ;
    s->scale = cfg->time_scale;
    if ((st = load_vehicle(s, cfg->vehicle, err)) != AUV_OK ||
        (st = load_world(s, cfg, err)) != AUV_OK) {
        free(s);
        return st;
    }
    s->def = eng_fleet_default_def();
    s->def.vehicle = &s->vehicle;
    s->def.count = cfg->count;
    s->def.integrator = integ;
    s->def.dt = cfg->dt;
    s->def.env = s->env;
    s->def.workers = cfg->workers;
    if (cfg->workers == 0)
        s->def.mode = ENG_MODE_SERIAL;
    else if (cfg->workers > 0)
        s->def.mode = cfg->count > 1 ? ENG_MODE_FLEET : ENG_MODE_EQUATIONS;
    else
        s->def.mode = ENG_MODE_AUTO;
    if ((st = auv_fleet_make(s, NULL, NULL, err)) != AUV_OK) {
        wld_close(&s->world);
        free(s);
        return st;
    }
    auv_pacing_reset(s);
    *out = s;
    return AUV_OK;
}

void auv_sim_destroy(auv_sim *sim)
{
    if (!sim)
        return;
    eng_fleet_destroy(sim->fleet);
    wld_close(&sim->world);
    free(sim->faults);
    free(sim);
}

const char *auv_sim_error(const auv_sim *sim) { return sim ? sim->err : "sim is NULL"; }
const char *auv_sim_notes(const auv_sim *sim) { return sim ? sim->notes : ""; }
int auv_sim_count(const auv_sim *sim) { return sim ? sim->count : 0; }
double auv_sim_dt(const auv_sim *sim) { return sim ? sim->dt : 0; }
const char *auv_sim_vehicle_name(const auv_sim *sim)
{
    return !sim ? "" : sim->vehicle.name[0] ? sim->vehicle.name : "vehicle";
}
const char *auv_sim_world_name(const auv_sim *sim) { return sim ? sim->world_label : ""; }

/* ------------------------------------------------------------------------
 * State and commands
 * ---------------------------------------------------------------------- */

/* The checks every per-vehicle call starts with. */
static auv_status check_vehicle(const auv_sim *sim, int vehicle, const void *p, const char *fn)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!p)
        return auv_fail(sim, AUV_ERR_NULL, "%s: the output/input pointer is NULL", fn);
    if (vehicle < 0 || vehicle >= sim->count)
        return auv_fail(sim, AUV_ERR_ARGUMENT, "%s: vehicle %d: this sim has vehicles 0 to %d",
                        fn, vehicle, sim->count - 1);
    return AUV_OK;
}

static void state_out(const dyn_state *d, auv_state *o)
{
    memcpy(o->pos, d->pos, sizeof o->pos);
    memcpy(o->quat, d->quat, sizeof o->quat);
    memcpy(o->nu, d->nu, sizeof o->nu);
    memcpy(o->act, d->act, sizeof o->act);
    dyn_state_euler(d, &o->euler[0], &o->euler[1], &o->euler[2]);
}

auv_status auv_sim_state(const auv_sim *sim, int vehicle, auv_state *out, size_t size)
{
    auv_status st = check_vehicle(sim, vehicle, out, "auv_sim_state");
    if (st != AUV_OK)
        return st;
    if (size != sizeof *out)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_state: size %zu, auv_state is %zu bytes",
                        size, sizeof *out);
    state_out(&eng_fleet_states(sim->fleet)[vehicle], out);
    return auv_ok(sim);
}

auv_status auv_sim_states(const auv_sim *sim, auv_state *out, int count, size_t size)
{
    auv_status st = check_vehicle(sim, 0, out, "auv_sim_states");
    if (st != AUV_OK)
        return st;
    if (size != sizeof *out || count != sim->count)
        return auv_fail(sim, AUV_ERR_SIZE,
                        "auv_sim_states: %d states of %zu bytes asked, the sim has %d of %zu",
                        count, size, sim->count, sizeof *out);
    const dyn_state *d = eng_fleet_states(sim->fleet);
    for (int i = 0; i < count; i++)
        state_out(&d[i], &out[i]);
    return auv_ok(sim);
}

auv_status auv_sim_set_state(auv_sim *sim, int vehicle, const auv_state *s, size_t size)
{
    auv_status st = check_vehicle(sim, vehicle, s, "auv_sim_set_state");
    if (st != AUV_OK)
        return st;
    if (size != sizeof *s)
        return auv_fail(sim, AUV_ERR_SIZE,
                        "auv_sim_set_state: size %zu, auv_state is %zu bytes", size, sizeof *s);
    /* euler is derived: only the integrated part is checked and used. */
    if (!all_finite(s->pos, 3) || !all_finite(s->quat, 4) || !all_finite(s->nu, 6) ||
        !all_finite(s->act, AUV_COMMAND_LEN))
        return auv_fail(sim, AUV_ERR_NONFINITE,
                        "auv_sim_set_state: vehicle %d: a NaN or inf in pos, quat, nu or act",
                        vehicle);
    const double qn = sqrt(s->quat[0] * s->quat[0] + s->quat[1] * s->quat[1] +
                           s->quat[2] * s->quat[2] + s->quat[3] * s->quat[3]);
    if (fabs(qn - 1) > 1e-9)
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_set_state: vehicle %d: quaternion norm %.12g, must be 1 "
                        "(auv_quat_from_euler makes one)",
                        vehicle, qn);
    dyn_state *d = &eng_fleet_states(sim->fleet)[vehicle];
    memcpy(d->pos, s->pos, sizeof d->pos);
    memcpy(d->quat, s->quat, sizeof d->quat);
    memcpy(d->nu, s->nu, sizeof d->nu);
    memcpy(d->act, s->act, sizeof d->act);
    return auv_ok(sim);
}

void auv_quat_from_euler(double phi, double theta, double psi, double quat[4])
{
    if (!quat)
        return;
    dyn_state s = dyn_state_zero();
    dyn_state_set_euler(&s, phi, theta, psi);
    memcpy(quat, s.quat, sizeof s.quat);
}

static int first_nonfinite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return (int)i;
    return -1;
}

auv_status auv_sim_set_command(auv_sim *sim, int vehicle, const double *cmd, size_t n)
{
    auv_status st = check_vehicle(sim, vehicle, cmd, "auv_sim_set_command");
    if (st != AUV_OK)
        return st;
    if (n != AUV_COMMAND_LEN)
        return auv_fail(sim, AUV_ERR_SIZE,
                        "auv_sim_set_command: %zu values, a command has %d (rudder, stern, "
                        "bow_port, bow_stbd, rpm)",
                        n, AUV_COMMAND_LEN);
    const int bad = first_nonfinite(cmd, n);
    if (bad >= 0)
        return auv_fail(sim, AUV_ERR_NONFINITE,
                        "auv_sim_set_command: vehicle %d: %s is %g: commands left as they were",
                        vehicle, dyn_actuator_name((dyn_actuator)bad), cmd[bad]);
    memcpy(eng_fleet_commands(sim->fleet)[vehicle].act, cmd, n * sizeof *cmd);
    return auv_ok(sim);
}

auv_status auv_sim_set_commands(auv_sim *sim, const double *cmds, size_t n)
{
    auv_status st = check_vehicle(sim, 0, cmds, "auv_sim_set_commands");
    if (st != AUV_OK)
        return st;
    if (n != (size_t)sim->count * AUV_COMMAND_LEN)
        return auv_fail(sim, AUV_ERR_SIZE,
                        "auv_sim_set_commands: %zu values, %d vehicles need %d",
                        n, sim->count, sim->count * AUV_COMMAND_LEN);
    const int bad = first_nonfinite(cmds, n);
    if (bad >= 0)
        return auv_fail(sim, AUV_ERR_NONFINITE,
                        "auv_sim_set_commands: vehicle %d: %s is %g: commands left as they were",
                        bad / AUV_COMMAND_LEN,
                        dyn_actuator_name((dyn_actuator)(bad % AUV_COMMAND_LEN)), cmds[bad]);
    dyn_command *c = eng_fleet_commands(sim->fleet);
    for (int i = 0; i < sim->count; i++)
        memcpy(c[i].act, cmds + (size_t)i * AUV_COMMAND_LEN, sizeof c[i].act);
    return auv_ok(sim);
}

auv_status auv_sim_command(const auv_sim *sim, int vehicle, double *cmd, size_t n)
{
    auv_status st = check_vehicle(sim, vehicle, cmd, "auv_sim_command");
    if (st != AUV_OK)
        return st;
    if (n != AUV_COMMAND_LEN)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_command: %zu values, a command has %d", n,
                        AUV_COMMAND_LEN);
    memcpy(cmd, eng_fleet_commands(sim->fleet)[vehicle].act, n * sizeof *cmd);
    return auv_ok(sim);
}

auv_status auv_sim_limits(const auv_sim *sim, double *limits, size_t n)
{
    auv_status st = check_vehicle(sim, 0, limits, "auv_sim_limits");
    if (st != AUV_OK)
        return st;
    if (n != AUV_COMMAND_LEN)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_limits: %zu values, there are %d", n,
                        AUV_COMMAND_LEN);
    memcpy(limits, sim->vehicle.act_max, n * sizeof *limits);
    return auv_ok(sim);
}

/* ------------------------------------------------------------------------
 * Stepping
 * ---------------------------------------------------------------------- */

static void sleep_until(double t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)floor(t);
    ts.tv_nsec = (long)((t - floor(t)) * 1e9);
    if (ts.tv_nsec >= 1000000000L) {
        ts.tv_sec++;
        ts.tv_nsec -= 1000000000L;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

/* Wait for step n's wall time, as eng_sim's dynamics thread does: ahead,
 * sleep; a little behind, step at once (catching up); more than
 * MAX_CATCH_UP steps behind, give the time up rather than spiral. */
static void pace(auv_sim *sim)
{
    const double step_wall = sim->dt / sim->scale;
    const double due = sim->wall_ref + (double)(sim->n - sim->n_ref) * step_wall;
    const double now = auv_now_s();
    if (now < due) {
        sleep_until(due);
    } else if (now - due > MAX_CATCH_UP * step_wall) {
        sim->slipped += (now - due) * sim->scale;
        sim->late++;
        auv_pacing_reset(sim);
    } else if (now - due > step_wall) {
        sim->late++;
    }
}

static auv_status step_once(auv_sim *sim)
{
    if (sim->scale > 0)
        pace(sim);
    const double t = (double)sim->n * sim->dt;
    auv_faults_apply(sim); /* after the caller's commands, as `auvsim run` after the tape's */
    const int newly = eng_fleet_step(sim->fleet);
    sim->n++;
    if (newly == 0)
        return AUV_OK;
    for (int i = 0; i < sim->count; i++) {
        const char *why = eng_fleet_frozen_reason(sim->fleet, i);
        if (why) {
            snprintf(sim->blown_msg, sizeof sim->blown_msg,
                     "t = %.6g s: vehicle %d blew up and is left as it was: %s", t, i, why);
            break;
        }
    }
    sim->blown = true;
    return auv_fail(sim, AUV_ERR_BLOWN_UP, "%s", sim->blown_msg);
}

auv_status auv_sim_step(auv_sim *sim, long steps)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (steps < 0)
        return auv_fail(sim, AUV_ERR_ARGUMENT, "auv_sim_step: %ld steps: must be >= 0", steps);
    if (sim->blown)
        return auv_fail(sim, AUV_ERR_BLOWN_UP,
                        "auv_sim_step refused: the simulation blew up (%s); load a snapshot "
                        "or create a new sim",
                        sim->blown_msg);
    const double w0 = auv_now_s();
    for (long k = 0; k < steps; k++) {
        auv_status st = step_once(sim);
        if (st != AUV_OK) {
            sim->last_call_wall = auv_now_s() - w0;
            return st;
        }
    }
    sim->last_call_wall = auv_now_s() - w0;
    return auv_ok(sim);
}

auv_status auv_sim_step_to(auv_sim *sim, double t)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!isfinite(t))
        return auv_fail(sim, AUV_ERR_NONFINITE, "auv_sim_step_to: t is %g", t);
    const double now = (double)sim->n * sim->dt;
    const double k = (t - now) / sim->dt;
    const double steps = round(k);
    if (steps < 0 || fabs(k - steps) > 1e-6 || steps > 1e15)
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_step_to: t = %.10g s is %s (now %.10g s, dt %g s)", t,
                        steps < 0 ? "in the past" : "not a whole number of steps away", now,
                        sim->dt);
    return auv_sim_step(sim, (long)steps);
}

double auv_sim_time(const auv_sim *sim) { return sim ? (double)sim->n * sim->dt : 0; }
uint64_t auv_sim_steps(const auv_sim *sim) { return sim ? sim->n : 0; }

auv_status auv_sim_set_time_scale(auv_sim *sim, double scale)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (!(scale == 0 || (scale >= 0.01 && scale <= 1000)))
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_set_time_scale: %g: 0 (lockstep) or 0.01 to 1000 "
                        "(1 = real time)",
                        scale);
    sim->scale = scale;
    auv_pacing_reset(sim);
    return auv_ok(sim);
}

auv_status auv_sim_timing(const auv_sim *sim, auv_timing *out, size_t size)
{
    auv_status st = check_vehicle(sim, 0, out, "auv_sim_timing");
    if (st != AUV_OK)
        return st;
    if (size != sizeof *out)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_timing: size %zu, auv_timing is %zu", size,
                        sizeof *out);
    out->time_scale = sim->scale;
    out->late_steps = sim->late;
    out->slipped_s = sim->slipped;
    out->step_wall_s = sim->last_call_wall;
    return auv_ok(sim);
}

/* ------------------------------------------------------------------------
 * Forces and contacts
 * ---------------------------------------------------------------------- */

auv_status auv_sim_forces(const auv_sim *sim, int vehicle, auv_forces *out, size_t size)
{
    auv_status st = check_vehicle(sim, vehicle, out, "auv_sim_forces");
    if (st != AUV_OK)
        return st;
    if (size != sizeof *out)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_forces: size %zu, auv_forces is %zu", size,
                        sizeof *out);
    /* The first stage of the next step: dyn_step's forces_out, here without
     * stepping (the fleet's own copy is the previous step's). */
    dyn_deriv d;
    dyn_forces f;
    dyn_derivative(&sim->vehicle, &eng_fleet_states(sim->fleet)[vehicle],
                   &eng_fleet_commands(sim->fleet)[vehicle], &sim->env, &d, &f, NULL, NULL);
    memcpy(out->tau, f.tau, sizeof out->tau);
    memcpy(out->nu_dot, f.nu_dot, sizeof out->nu_dot);
    memcpy(out->part, f.part, sizeof out->part);
    return auv_ok(sim);
}

auv_status auv_sim_contacts(const auv_sim *sim, int vehicle, auv_contact *out, int max,
                            size_t size, int *kept, int *total)
{
    auv_status st = check_vehicle(sim, vehicle, kept, "auv_sim_contacts");
    if (st != AUV_OK)
        return st;
    if (max < 0 || (max > 0 && !out))
        return auv_fail(sim, max < 0 ? AUV_ERR_ARGUMENT : AUV_ERR_NULL,
                        "auv_sim_contacts: %s", max < 0 ? "max < 0" : "out is NULL");
    if (size != sizeof(auv_contact))
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_contacts: size %zu, auv_contact is %zu",
                        size, sizeof(auv_contact));
    dyn_contact_set set;
    dyn_contacts_find(&sim->vehicle, &eng_fleet_states(sim->fleet)[vehicle], &sim->env, &set);
    const int n = set.kept < max ? set.kept : max;
    for (int k = 0; k < n; k++) {
        const dyn_contact *c = &set.c[k];
        memcpy(out[k].point, c->point, sizeof out[k].point);
        memcpy(out[k].normal, c->normal, sizeof out[k].normal);
        out[k].depth = c->depth;
        out[k].speed = c->speed;
        out[k].force = c->force;
        out[k].material = c->material;
        out[k].feature = c->feature;
    }
    *kept = n;
    if (total)
        *total = set.count;
    return auv_ok(sim);
}

const char *auv_axis_name(int axis)
{
    return axis >= 0 && axis < DYN_AXIS_COUNT ? dyn_axis_name((dyn_axis)axis) : NULL;
}
const char *auv_part_name(int part)
{
    return part >= 0 && part < DYN_PART_COUNT ? dyn_part_name((dyn_part)part) : NULL;
}
const char *auv_actuator_name(int act)
{
    return act >= 0 && act < DYN_ACT_COUNT ? dyn_actuator_name((dyn_actuator)act) : NULL;
}
const char *auv_material_name(int m)
{
    return m >= 0 && m < DYN_MAT_COUNT ? dyn_material_name((dyn_material)m) : NULL;
}
const char *auv_feature_name(int f)
{
    return f >= 0 && f < DYN_FEAT_COUNT ? dyn_feature_name((dyn_feature)f) : NULL;
}

double auv_angle_unwrap(double prev, double psi) { return dyn_angle_unwrap(prev, psi); }
