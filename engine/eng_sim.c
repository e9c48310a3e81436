/* SPDX-License-Identifier: MIT
 * The real-time simulator: the dynamics thread of Fig 6.15.
 *
 * Pacing: step n is due at wall time ref + (n - n_ref) dt / scale on the
 * monotonic clock. Ahead of time the thread sleeps (absolute deadline, 1 ns
 * timer slack); behind, it steps without sleeping, which catches up. When it
 * is more than max_catch_up steps behind (a stall) it stops trying: the
 * reference is moved to now and the lost time is counted as slipped, so a
 * long stall never turns into a spiral of catch-up work.
 *
 * Commands arrive through the SPSC queue stamped with a sim time; one acts
 * from the first step that starts at or after its stamp. The recorder writes
 * every change of the actuator commands at the time of the step it acted
 * on, so replaying the tape applies it to the same step: a replay
 * reproduces the run exactly. */
#define _GNU_SOURCE
#include "eng.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <time.h>

#define MSG_RING 64
#define MSG_LEN 256

struct eng_sim {
    eng_sim_def def;
    dyn_vehicle vehicle; /* the sim's copy: on-line edits change it */
    eng_fleet *fleet;
    eng_queue queue;
    eng_triple snaps;
    pthread_t thread;
    _Atomic int quit;
    _Atomic int finished;

    /* Startup handshake: the fleet is created on the dynamics thread (so
     * that --pin places that thread), and creation errors come back. */
    pthread_mutex_t lock;
    pthread_cond_t ready_cv;
    int ready; /* 0 starting, 1 running, -1 failed */
    eng_error start_err;

    char msgs[MSG_RING][MSG_LEN];
    int msg_head, msg_count; /* under lock */
    char failure[MSG_LEN];   /* under lock */

    dyn_tape_player player;
    dyn_faults faults; /* the actuator faults in force (dynamics thread) */
    dyn_sensor_faults sensor_faults; /* the sensor faults struck (dynamics thread) */
    dyn_tape_writer writer;
    bool recording;
    dyn_command recorded;
    uint8_t *reported; /* frozen vehicles already announced */
    uint8_t *frozen;   /* per vehicle, for the fleet hook */
    bool joined;
    char failure_copy[MSG_LEN];
    int rt_priority; /* granted (dynamics thread) */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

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

static void post(eng_sim *s, const char *fmt, ...)
{
    char buf[MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    pthread_mutex_lock(&s->lock);
    int slot = (s->msg_head + s->msg_count) % MSG_RING;
    if (s->msg_count == MSG_RING) {
        s->msg_head = (s->msg_head + 1) % MSG_RING; /* drop the oldest */
        s->msg_count--;
    }
    memcpy(s->msgs[slot], buf, sizeof buf);
    s->msg_count++;
    pthread_mutex_unlock(&s->lock);
}

static void fail(eng_sim *s, const char *fmt, ...)
{
    char buf[MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    pthread_mutex_lock(&s->lock);
    if (!s->failure[0])
        memcpy(s->failure, buf, sizeof buf);
    pthread_mutex_unlock(&s->lock);
    post(s, "%s", buf);
}

eng_sim_def eng_sim_default_def(void)
{
    eng_sim_def d;
    memset(&d, 0, sizeof d);
    d.fleet = eng_fleet_default_def();
    d.init = dyn_state_zero();
    d.time_scale = 1.0;
    d.max_catch_up = 10;
    return d;
}

typedef struct pacing {
    double scale;  /* 0: as fast as possible */
    double wall_ref;
    uint64_t n_ref;
    uint64_t late;
    double slipped;
    /* real-time factor, CPU share and step time over the last ~0.5 s */
    double rtf_wall, rtf;
    uint64_t rtf_n;
    double cpu_ref, cpu_share;
    double step_sum, step_mean;
} pacing;

static double thread_cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The run statistics of the snapshot (dynamics thread). */
static void run_stats(const eng_sim *s, uint64_t n, const pacing *pc, eng_run_stats *o)
{
    const eng_barrier_stats b = eng_fleet_barrier_stats(s->fleet);
    o->mode = (int)eng_fleet_mode(s->fleet);
    o->threads = eng_fleet_threads(s->fleet);
    o->bar_rounds = b.rounds;
    o->rounds_per_step = n ? (double)b.rounds / (double)n : 0;
    o->bar_mean_wait_s = b.mean_wait_s;
    o->bar_max_wait_s = b.max_wait_s;
    o->cpu_share = pc->cpu_share;
    o->step_mean_s = pc->step_mean;
    o->rt_priority = s->rt_priority;
}

static void pacing_reset(pacing *p, uint64_t n)
{
    p->wall_ref = now_s();
    p->n_ref = n;
}

static void publish(eng_sim *s, uint64_t n, bool paused, const pacing *pc)
{
    eng_snapshot *o = eng_triple_write_slot(&s->snaps);
    const dyn_state *st = &eng_fleet_states(s->fleet)[0];
    o->step = n;
    o->t = (double)n * s->def.fleet.dt;
    o->state = *st;
    dyn_state_hmatrix(st, o->hmatrix);
    dyn_state_euler(st, &o->phi, &o->theta, &o->psi);
    o->heading = dyn_heading(st);
    o->forces = eng_fleet_forces(s->fleet)[0];
    o->cmd = eng_fleet_commands(s->fleet)[0];
    o->faults = s->faults;
    o->sensor_faults = s->sensor_faults;
    o->paused = paused;
    o->frozen = eng_fleet_frozen_reason(s->fleet, 0) != NULL;
    o->time_scale = pc->scale;
    o->real_time_factor = pc->rtf;
    o->late_steps = pc->late;
    o->slipped_s = pc->slipped;
    run_stats(s, n, pc, &o->run);
    o->control_size = 0;
    if (s->def.control_report) {
        const size_t k = s->def.control_report(s->def.fleet.control_ctx, n, st, o->control,
                                               sizeof o->control);
        o->control_size = k <= sizeof o->control ? k : 0;
    }
    o->wall_s = now_s();
    eng_triple_publish(&s->snaps);
}

/* Commands of vehicle 0 go to every vehicle of the fleet. */
static void broadcast_cmd(eng_sim *s)
{
    dyn_command *c = eng_fleet_commands(s->fleet);
    for (int i = 1; i < eng_fleet_count(s->fleet); i++)
        c[i] = c[0];
}

static void record_if_changed(eng_sim *s, double t)
{
    if (!s->recording)
        return;
    const dyn_command *c = &eng_fleet_commands(s->fleet)[0];
    if (memcmp(c, &s->recorded, sizeof *c) == 0)
        return;
    if (dyn_tape_writer_command(&s->writer, t, c) != 0) {
        fail(s, "recorder: cannot write to %s: recording stopped", s->def.record_path);
        s->recording = false;
        return;
    }
    s->recorded = *c;
}

/* A fault struck from the window (a key): in force from this step, and on
 * the tape as its fault line, so that a replay strikes it at the same step. */
static void strike_live_fault(eng_sim *s, double t, int kind, double value)
{
    if (kind < 0 || kind >= DYN_FAULT_KIND_COUNT || !isfinite(value)) {
        post(s, "ignored a fault with kind %d, value %g", kind, value);
        return;
    }
    dyn_faults_strike(&s->faults, kind, value);
    if (s->recording && dyn_tape_writer_fault(&s->writer, t, kind, value) != 0) {
        fail(s, "recorder: cannot write to %s: recording stopped", s->def.record_path);
        s->recording = false;
    }
}

/* A sensor fault struck on the controller's sensors (a key in the window, a
 * replayed tape's line): the dynamics has nothing to hold, but the snapshot
 * shows it and the tape says what happened. */
static void record_sensor_fault(eng_sim *s, double t, int kind, double value)
{
    if (dyn_sensor_faults_strike(&s->sensor_faults, kind, value) != 0) {
        post(s, "ignored a sensor fault with kind %d, value %g", kind, value);
        return;
    }
    if (s->recording && dyn_tape_writer_sensor_fault(&s->writer, t, kind, value) != 0) {
        fail(s, "recorder: cannot write to %s: recording stopped", s->def.record_path);
        s->recording = false;
    }
}

/* The faults in force at the step starting at t: the tape's due now, then
 * their holds on whatever the tape, the keys and the controller commanded. */
static void apply_faults(eng_sim *s, double t, dyn_command *cmds)
{
    if (s->def.tape) {
        const int first = s->player.next_fault;
        const int n = dyn_tape_player_faults(&s->player, t, s->def.fleet.dt, &s->faults);
        /* A replay being recorded keeps the tape's faults on the new tape. */
        for (int i = first; i < first + n && s->recording; i++) {
            const dyn_tape_fault *f = &s->def.tape->faults[i];
            if (dyn_tape_writer_fault(&s->writer, t, f->kind, f->value) != 0) {
                fail(s, "recorder: cannot write to %s: recording stopped", s->def.record_path);
                s->recording = false;
            }
        }
    }
    if (s->def.tape) {
        /* A replay being recorded keeps the tape's sensor_fault lines too. */
        int first = 0;
        const int n = dyn_tape_player_sensor_faults(&s->player, t, s->def.fleet.dt, &first);
        for (int i = first; i < first + n; i++)
            record_sensor_fault(s, t, s->def.tape->sensor_faults[i].kind,
                                s->def.tape->sensor_faults[i].value);
    }
    if (!s->faults.struck)
        return;
    dyn_faults_apply(&s->faults, &s->vehicle, &cmds[0]);
    broadcast_cmd(s);
}

/* The faults a restarted sim starts with, as fault lines at t = 0. */
static int record_init_faults(dyn_tape_writer *w, const dyn_faults *f)
{
    static const int fins[3][3] = {{DYN_ACT_RUDDER, DYN_FAULT_RUDDER_JAM, DYN_FAULT_RUDDER_LOST},
                                   {DYN_ACT_STERN, DYN_FAULT_STERN_JAM, DYN_FAULT_STERN_LOST},
                                   {DYN_ACT_BOW_PORT, DYN_FAULT_BOW_JAM, DYN_FAULT_BOW_LOST}};
    int bad = 0;
    for (int i = 0; i < 3; i++) {
        const int a = fins[i][0];
        if (!(f->held & (1u << a)))
            continue;
        if (f->hold[a] == 0 && (f->struck & (1u << fins[i][2])))
            bad |= dyn_tape_writer_fault(w, 0, fins[i][2], 0);
        else
            bad |= dyn_tape_writer_fault(w, 0, fins[i][1], f->hold[a]);
    }
    if (f->rpm_fraction == 0 && (f->struck & (1u << DYN_FAULT_PROP_LOST)))
        bad |= dyn_tape_writer_fault(w, 0, DYN_FAULT_PROP_LOST, 0);
    else if (f->rpm_fraction < 1)
        bad |= dyn_tape_writer_fault(w, 0, DYN_FAULT_PROP_LIMIT, f->rpm_fraction);
    return bad ? -1 : 0;
}

/* The sensor faults a restarted sim starts with, as sensor_fault lines at t = 0. */
static int record_init_sensor_faults(dyn_tape_writer *w, const dyn_sensor_faults *f)
{
    int bad = 0;
    for (int k = 0; k < DYN_SENSOR_FAULT_COUNT; k++)
        if (f->struck & (1u << k))
            bad |= dyn_tape_writer_sensor_fault(w, 0, k, f->rate[k]);
    return bad ? -1 : 0;
}

/* Apply queued commands due at step time t. Returns true when a single step
 * was asked for. */
static bool drain_commands(eng_sim *s, double t, bool *paused, pacing *pc, uint64_t n)
{
    eng_cmd c;
    const double eps = 1e-6 * s->def.fleet.dt;
    while (eng_queue_peek(&s->queue, &c)) {
        if (c.t >= 0 && c.t > t + eps)
            break; /* stamped for a later step */
        eng_queue_pop(&s->queue);
        switch (c.kind) {
        case ENG_CMD_ACTUATOR:
            if (c.key >= 0 && c.key < DYN_ACT_COUNT && isfinite(c.value)) {
                eng_fleet_commands(s->fleet)[0].act[c.key] = c.value;
                broadcast_cmd(s);
            } else {
                post(s, "ignored an actuator command with key %d, value %g", c.key, c.value);
            }
            break;
        case ENG_CMD_FAULT:
            strike_live_fault(s, t, c.key, c.value);
            break;
        case ENG_CMD_SENSOR_FAULT:
            record_sensor_fault(s, t, c.key, c.value);
            break;
        case ENG_CMD_PAUSE:
            *paused = c.value != 0;
            pacing_reset(pc, n);
            break;
        case ENG_CMD_STEP:
            /* One step per STEP command: leave the rest for after it. */
            return *paused;
        case ENG_CMD_TIME_SCALE:
            if (c.value == 0 || (c.value >= 0.01 && c.value <= 1000)) {
                pc->scale = c.value;
                pacing_reset(pc, n);
            } else {
                post(s, "time scale %g refused (0.01 to 1000, or 0 for as fast as possible)",
                     c.value);
            }
            break;
        case ENG_CMD_CONTROL:
            if (s->def.control_command && isfinite(c.value))
                s->def.control_command(s->def.fleet.control_ctx, n, c.key, c.value);
            else
                post(s, "ignored a controller command (key %d): %s", c.key,
                     s->def.control_command ? "not a number" : "no controller");
            break;
        case ENG_CMD_SET_PARAM: {
            dyn_error err;
            const char *name = dyn_param_name((dyn_param_id)c.key);
            if (c.key < 0 || c.key >= DYN_PARAM_COUNT ||
                dyn_vehicle_set(&s->vehicle, name, c.value, &err) != 0) {
                post(s, "coefficient edit refused: %s",
                     c.key < 0 || c.key >= DYN_PARAM_COUNT ? "unknown parameter" : err.msg);
            } else {
                eng_fleet_set_vehicle(s->fleet, &s->vehicle);
                post(s, "%s = %g: mass matrix re-inverted", name, c.value);
            }
            break;
        }
        }
    }
    return false;
}

/* The controller of every vehicle not frozen, at the start of step n, with
 * the inputs eng_fleet_step would give it (its own call is switched off):
 * the commands it writes are then recorded at this step. */
static void run_control(eng_sim *s, uint64_t n)
{
    eng_control_fn *fn = s->def.fleet.control;
    if (!fn)
        return;
    dyn_state *st = eng_fleet_states(s->fleet);
    dyn_command *cmd = eng_fleet_commands(s->fleet);
    for (int i = 0; i < eng_fleet_count(s->fleet); i++)
        if (!eng_fleet_frozen_reason(s->fleet, i))
            fn(s->def.fleet.control_ctx, i, n, &st[i], &cmd[i]);
}

/* Every vehicle's state to the fleet hook (the DIS link's publisher). */
static void call_fleet_hook(eng_sim *s, uint64_t n)
{
    if (!s->def.fleet_hook)
        return;
    const int count = eng_fleet_count(s->fleet);
    for (int i = 0; i < count; i++)
        s->frozen[i] = eng_fleet_frozen_reason(s->fleet, i) != NULL;
    s->def.fleet_hook(s->def.fleet_hook_user, n, (double)n * s->def.fleet.dt,
                      eng_fleet_states(s->fleet), eng_fleet_forces(s->fleet), count, s->frozen);
}

static void *dynamics_main(void *arg)
{
    eng_sim *s = arg;
    prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
    eng_fleet_def fd = s->def.fleet;
    fd.vehicle = &s->vehicle;
    fd.control = NULL; /* called by run_control, before the recorder looks */
    if (s->def.rt_priority > 0) {
        /* Before the fleet starts its workers: they inherit the policy. */
        struct sched_param sp = {.sched_priority = s->def.rt_priority};
        const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
        if (rc == 0)
            s->rt_priority = s->def.rt_priority;
        else
            post(s, "real-time priority refused (%s): the dynamics run at normal priority",
                 strerror(rc));
    }
    eng_error err;
    eng_fleet *fleet = eng_fleet_create(&fd, &err);
    pthread_mutex_lock(&s->lock);
    if (!fleet) {
        s->start_err = err;
        s->ready = -1;
        pthread_cond_signal(&s->ready_cv);
        pthread_mutex_unlock(&s->lock);
        return NULL;
    }
    s->fleet = fleet;
    s->reported = calloc((size_t)eng_fleet_count(fleet), 1);
    s->frozen = calloc((size_t)eng_fleet_count(fleet), 1);
    s->ready = s->reported && s->frozen ? 1 : -1;
    if (s->ready != 1)
        snprintf(s->start_err.msg, sizeof s->start_err.msg, "out of memory");
    const int started = s->ready;
    pthread_cond_signal(&s->ready_cv);
    pthread_mutex_unlock(&s->lock);
    if (started != 1)
        return NULL; /* eng_sim_create frees what was made */

    const double dt = s->def.fleet.dt;
    const int count = eng_fleet_count(fleet);
    dyn_state *states = eng_fleet_states(fleet);
    dyn_command *cmds = eng_fleet_commands(fleet);
    for (int i = 0; i < count; i++) {
        states[i] = s->def.init;
        cmds[i] = s->def.init_cmd;
    }
    /* A tape's init line sets the actuator states and, with them, the
     * commands; a different initial command is recorded at t = 0. */
    memcpy(s->recorded.act, s->def.init.act, sizeof s->recorded.act);
    pacing pc = {.scale = s->def.time_scale};
    pacing_reset(&pc, 0);
    pc.rtf_wall = pc.wall_ref;
    pc.cpu_ref = thread_cpu_s();
    const int max_catch = s->def.max_catch_up > 0 ? s->def.max_catch_up : 10;
    bool paused = s->def.start_paused;
    uint64_t n = 0;
    if (s->def.hook)
        s->def.hook(s->def.hook_user, 0, &states[0]);
    call_fleet_hook(s, 0);
    publish(s, 0, paused, &pc);
    while (!atomic_load_explicit(&s->quit, memory_order_acquire)) {
        const double t = (double)n * dt;
        if (s->def.stop_at > 0 && t >= s->def.stop_at - 1e-6 * dt)
            break;
        bool single = drain_commands(s, t, &paused, &pc, n);
        if (paused && !single) {
            publish(s, n, true, &pc);
            sleep_until(now_s() + 0.001);
            continue;
        }
        if (s->def.tape && dyn_tape_player_advance(&s->player, t, dt, &cmds[0]) > 0)
            broadcast_cmd(s);
        run_control(s, n);
        apply_faults(s, t, cmds);
        record_if_changed(s, t);
        if (pc.scale > 0 && !single) {
            const double due = pc.wall_ref + (double)(n - pc.n_ref) * dt / pc.scale;
            double now = now_s();
            if (now < due) {
                sleep_until(due);
            } else if (now - due > max_catch * dt / pc.scale) {
                /* A stall: give up the lost time rather than spiral. */
                pc.slipped += (now - due) * pc.scale;
                pc.late++;
                pacing_reset(&pc, n);
            } else if (now - due > dt / pc.scale) {
                pc.late++;
            }
        }
        const double s0 = now_s();
        int newly = eng_fleet_step(fleet);
        pc.step_sum += now_s() - s0;
        n++;
        if (newly) {
            for (int i = 0; i < count; i++) {
                const char *why = eng_fleet_frozen_reason(fleet, i);
                if (why && !s->reported[i]) {
                    s->reported[i] = 1;
                    fail(s, "t = %.6g s: vehicle %d blew up and is frozen: %s", t, i, why);
                }
            }
            if (eng_fleet_frozen_count(fleet) == count)
                break;
        }
        if (s->def.hook)
            s->def.hook(s->def.hook_user, n, &states[0]);
        call_fleet_hook(s, n);
        const double w = now_s();
        if (w - pc.rtf_wall > 0.5) {
            const double cpu = thread_cpu_s();
            pc.rtf = (double)(n - pc.rtf_n) * dt / (w - pc.rtf_wall);
            pc.cpu_share = (cpu - pc.cpu_ref) / (w - pc.rtf_wall);
            pc.step_mean = n > pc.rtf_n ? pc.step_sum / (double)(n - pc.rtf_n) : 0;
            pc.cpu_ref = cpu;
            pc.step_sum = 0;
            pc.rtf_wall = w;
            pc.rtf_n = n;
        }
        publish(s, n, paused, &pc);
    }
    if (s->recording) {
        dyn_tape_writer_close(&s->writer, (double)n * dt);
        s->recording = false;
    }
    atomic_store_explicit(&s->finished, 1, memory_order_release);
    return NULL;
}

eng_sim *eng_sim_create(const eng_sim_def *def, eng_error *err)
{
    if (def->time_scale < 0 || (def->time_scale > 0 && def->time_scale < 0.01) ||
        def->time_scale > 1000) {
        snprintf(err->msg, sizeof err->msg,
                 "time scale %g: must be 0.01 to 1000, or 0 for as fast as possible",
                 def->time_scale);
        return NULL;
    }
    if (!def->fleet.vehicle) {
        snprintf(err->msg, sizeof err->msg, "no vehicle");
        return NULL;
    }
    eng_sim *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return NULL;
    }
    s->def = *def;
    s->vehicle = *def->fleet.vehicle;
    eng_queue_init(&s->queue);
    eng_triple_init(&s->snaps);
    pthread_mutex_init(&s->lock, NULL);
    pthread_cond_init(&s->ready_cv, NULL);
    if (def->tape)
        dyn_tape_player_init(&s->player, def->tape);
    s->faults = def->init_faults;
    if (!s->faults.struck)
        dyn_faults_init(&s->faults);
    s->sensor_faults = def->init_sensor_faults;
    if (def->record_path) {
        dyn_error derr;
        if (dyn_tape_writer_open(&s->writer, def->record_path,
                                 def->vehicle_name ? def->vehicle_name : "vehicle", &def->init,
                                 &derr) != 0) {
            snprintf(err->msg, sizeof err->msg, "%s", derr.msg);
            pthread_cond_destroy(&s->ready_cv);
            pthread_mutex_destroy(&s->lock);
            free(s);
            return NULL;
        }
        s->recording = true;
        if (record_init_faults(&s->writer, &s->faults) != 0 ||
            record_init_sensor_faults(&s->writer, &s->sensor_faults) != 0) {
            snprintf(err->msg, sizeof err->msg, "%s: cannot write its fault lines",
                     def->record_path);
            fio_abort(&s->writer.out); /* no half-written tape */
            pthread_cond_destroy(&s->ready_cv);
            pthread_mutex_destroy(&s->lock);
            free(s);
            return NULL;
        }
    }
    if (pthread_create(&s->thread, NULL, dynamics_main, s) != 0) {
        snprintf(err->msg, sizeof err->msg, "cannot start the dynamics thread");
        if (s->recording)
            dyn_tape_writer_close(&s->writer, 0);
        free(s);
        return NULL;
    }
    pthread_mutex_lock(&s->lock);
    while (s->ready == 0)
        pthread_cond_wait(&s->ready_cv, &s->lock);
    int ok = s->ready == 1;
    pthread_mutex_unlock(&s->lock);
    if (!ok) {
        pthread_join(s->thread, NULL);
        *err = s->start_err;
        eng_fleet_destroy(s->fleet);
        free(s->reported);
        free(s->frozen);
        if (s->recording)
            dyn_tape_writer_close(&s->writer, 0);
        pthread_cond_destroy(&s->ready_cv);
        pthread_mutex_destroy(&s->lock);
        free(s);
        return NULL;
    }
    return s;
}

void eng_sim_destroy(eng_sim *s)
{
    if (!s)
        return;
    atomic_store_explicit(&s->quit, 1, memory_order_release);
    if (!s->joined)
        pthread_join(s->thread, NULL);
    eng_fleet_destroy(s->fleet);
    free(s->reported);
    free(s->frozen);
    pthread_cond_destroy(&s->ready_cv);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

bool eng_sim_command(eng_sim *s, const eng_cmd *c) { return eng_queue_push(&s->queue, c); }

const eng_snapshot *eng_sim_snapshot(eng_sim *s, bool *fresh)
{
    return eng_triple_read(&s->snaps, fresh);
}

bool eng_sim_message(eng_sim *s, char *buf, size_t size)
{
    pthread_mutex_lock(&s->lock);
    bool got = s->msg_count > 0;
    if (got) {
        snprintf(buf, size, "%s", s->msgs[s->msg_head]);
        s->msg_head = (s->msg_head + 1) % MSG_RING;
        s->msg_count--;
    }
    pthread_mutex_unlock(&s->lock);
    return got;
}

bool eng_sim_finished(eng_sim *s) { return atomic_load_explicit(&s->finished, memory_order_acquire); }

void eng_sim_wait(eng_sim *s)
{
    if (!s->joined) {
        pthread_join(s->thread, NULL);
        s->joined = true;
    }
}

const char *eng_sim_failure(eng_sim *s)
{
    pthread_mutex_lock(&s->lock);
    memcpy(s->failure_copy, s->failure, sizeof s->failure_copy);
    pthread_mutex_unlock(&s->lock);
    return s->failure_copy;
}

const eng_fleet *eng_sim_fleet(const eng_sim *s) { return s->fleet; }
