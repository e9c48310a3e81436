/* SPDX-License-Identifier: MIT
 * Fleets: N vehicles stepped together, serially, by equation workers, or by
 * blocks of vehicles.
 *
 * Determinism argument. A vehicle's step is a fixed sequence of dyn_
 * calls (dyn_step is dyn_stepper_begin, then per stage the six
 * dyn_equation_eval calls and dyn_stepper_stage, then dyn_stepper_finish).
 * Every mode performs exactly that sequence for every vehicle, on inputs
 * that only that vehicle's earlier calls produced; the equations of one
 * stage write disjoint slots and are read only after a barrier. No value is
 * ever combined across vehicles or threads, so the bits do not depend on
 * which thread ran what, or on how many threads there are.
 *
 * Scheduling is static (task j goes to thread j mod T), so no atomics are
 * needed to hand out work; the barrier is the only synchronisation. */
#define _GNU_SOURCE
#include "eng.h"
#include "eng_barrier.h"

#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define MAX_THREADS 256
#define MAX_VEHICLES 100000

typedef struct fleet_thread {
    struct eng_fleet *fleet;
    int index;
    pthread_t thread;
} fleet_thread;

/* Vehicles that blew up during a step, per thread, merged afterwards. */
typedef struct failure {
    int vehicle;
    char msg[sizeof(((dyn_error *)0)->msg)]; /* the whole dyn_error message */
} failure;

typedef struct failure_list {
    failure *items;
    int count, capacity;
} failure_list;

struct eng_fleet {
    eng_fleet_def def;
    dyn_vehicle vehicle; /* the fleet's own copy: workers read it during steps */
    int count;
    dyn_state *states;
    dyn_command *cmds;
    dyn_forces *forces;
    dyn_stepper *steppers; /* EQUATIONS mode */
    uint8_t *frozen;       /* 1: frozen for good */
    uint8_t *failing;      /* EQUATIONS mode: blew up in this step */
    char **reasons;        /* per frozen vehicle, lazily */
    int frozen_count;

    eng_mode mode;
    int threads; /* caller included */
    int block, nblocks;
    /* FLEET with workers: the next block to claim this step (reset by the
     * caller before the start barrier, which publishes it). */
    _Atomic int next_block;
    fleet_thread *pool;
    failure_list *fail; /* one per thread */
    eng_barrier bar;
    /* The one-block equation mode (one vehicle, or a few): instead of full
     * barriers, thread 0 posts "stage inputs ready" and waits for the
     * workers' "equations done" count; each worker sleeps once per stage
     * instead of twice, and thread 0 does the sums and integration as in
     * the thesis. */
    bool event_path;
    eng_event kin_ready;
    eng_count eq_done;
    _Atomic int quit;
    eng_topo *topo;
    char reason[400];
    char placement[600];
    pthread_mutex_t placement_lock;

    uint64_t bar_rounds;
    double bar_wait_s, bar_wait_max_s;
    uint64_t steps; /* steps taken: the n the controller is given */
    /* With pin, the creating thread (thread 0) is bound to core 0 for the
     * fleet's life; its binding before that, given back by destroy. Without
     * it the caller stays on core 0 after the fleet is gone, and every
     * thread it creates later inherits core 0: a later unpinned fleet's
     * workers would share that one core with it. */
    pthread_t creator;
    cpu_set_t creator_cpus;
    bool creator_saved;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

const char *eng_mode_name(eng_mode m)
{
    static const char *const n[] = {"auto", "serial", "equations", "fleet"};
    return m >= 0 && m < ENG_MODE_COUNT ? n[m] : "?";
}

eng_mode eng_mode_find(const char *name)
{
    for (int i = 0; i < ENG_MODE_COUNT; i++)
        if (strcmp(name, eng_mode_name((eng_mode)i)) == 0)
            return (eng_mode)i;
    return ENG_MODE_COUNT;
}

eng_fleet_def eng_fleet_default_def(void)
{
    eng_fleet_def d;
    memset(&d, 0, sizeof d);
    d.count = 1;
    d.mode = ENG_MODE_AUTO;
    d.workers = -1;
    d.integrator = DYN_RK4;
    d.dt = 0.01;
    return d;
}

static void record_failure(eng_fleet *f, int thread, int vehicle, const char *msg)
{
    failure_list *l = &f->fail[thread];
    if (l->count == l->capacity) {
        int cap = l->capacity ? 2 * l->capacity : 16;
        failure *n = realloc(l->items, (size_t)cap * sizeof *n);
        if (!n)
            abort();
        l->items = n;
        l->capacity = cap;
    }
    failure *it = &l->items[l->count++];
    it->vehicle = vehicle;
    snprintf(it->msg, sizeof it->msg, "%s", msg);
}

static void block_range(const eng_fleet *f, int b, int *lo, int *hi)
{
    *lo = b * f->block;
    *hi = *lo + f->block;
    if (*hi > f->count)
        *hi = f->count;
}

/* One round's wait of thread 0, for eng_fleet_barrier_stats. */
static void note_wait(eng_fleet *f, double w)
{
    f->bar_wait_s += w;
    f->bar_rounds++;
    if (w > f->bar_wait_max_s)
        f->bar_wait_max_s = w;
}

static void wait_bar(eng_fleet *f, int thread)
{
    if (thread == 0) {
        double t0 = now_s();
        eng_barrier_wait(&f->bar);
        note_wait(f, now_s() - t0);
    } else {
        eng_barrier_wait(&f->bar);
    }
}

/* The vehicle's controller, before its step (on the thread that steps it). */
static void control(eng_fleet *f, int i)
{
    if (f->def.control)
        f->def.control(f->def.control_ctx, i, f->steps, &f->states[i], &f->cmds[i]);
}

static void step_block(eng_fleet *f, int thread, int b)
{
    const dyn_vehicle *v = &f->vehicle;
    int lo, hi;
    block_range(f, b, &lo, &hi);
    for (int i = lo; i < hi; i++) {
        if (f->frozen[i])
            continue;
        control(f, i);
        dyn_error err;
        if (dyn_step(v, &f->states[i], &f->cmds[i], &f->def.env, f->def.dt, f->def.integrator,
                     &f->forces[i], NULL, NULL, &err) != DYN_OK)
            record_failure(f, thread, i, err.msg);
    }
}

/* FLEET and SERIAL: whole steps of vehicle blocks. With workers each thread
 * claims the next unstepped block until none is left, rather than owning
 * every T-th: the two vCPUs of these machines do not run at one speed (one
 * was measured 30 % slower for minutes at a time, its half of a 256-vehicle
 * fleet arriving 11 us late at every barrier), and a static split runs at
 * the slower one's pace. Which thread steps a vehicle cannot change its
 * step: each vehicle's step reads and writes that vehicle alone, so the
 * results stay bit-identical. */
static void step_blocks(eng_fleet *f, int thread)
{
    if (f->threads == 1) {
        for (int b = 0; b < f->nblocks; b++)
            step_block(f, thread, b);
        return;
    }
    for (;;) {
        const int b = atomic_fetch_add_explicit(&f->next_block, 1, memory_order_relaxed);
        if (b >= f->nblocks)
            return;
        step_block(f, thread, b);
    }
}

/* One equation of vehicles lo..hi-1 at the current stage. */
static void eq_range(eng_fleet *f, int axis, int lo, int hi)
{
    const dyn_vehicle *v = &f->vehicle;
    for (int i = lo; i < hi; i++) {
        if (f->frozen[i] || f->failing[i])
            continue;
        dyn_stepper *st = &f->steppers[i];
        dyn_equation_eval(v, &st->kin, (dyn_axis)axis, st->f.part[axis]);
    }
}

/* Stage k's sums for vehicles lo..hi-1, and after the last stage the
 * integration. Returns how many blew up (marked failing, recorded). */
static int stage_range(eng_fleet *f, int thread, int lo, int hi, int k, int stages)
{
    const dyn_vehicle *v = &f->vehicle;
    int failed = 0;
    for (int i = lo; i < hi; i++) {
        if (f->frozen[i] || f->failing[i])
            continue;
        dyn_error err;
        dyn_stepper *st = &f->steppers[i];
        dyn_status rc = dyn_stepper_stage(st, v, &f->cmds[i], &f->def.env, f->def.dt,
                                          f->def.integrator, &err);
        if (rc == DYN_OK && k == stages - 1)
            rc = dyn_stepper_finish(st, v, &f->def.env, f->def.dt, f->def.integrator,
                                    &f->states[i], &f->forces[i], &err);
        if (rc != DYN_OK) {
            f->failing[i] = 1;
            record_failure(f, thread, i, err.msg);
            failed++;
        }
    }
    return failed;
}

/* EQUATIONS: per stage, the six equations of every vehicle block as tasks,
 * then the stage sums (and, after the last stage, the integration) by
 * blocks. With one vehicle and six workers this is the thesis's Fig 6.15:
 * worker k computes equation k, the dynamics thread (thread 0) forms
 * M^-1 tau and integrates. */
static void step_equations(eng_fleet *f, int thread)
{
    const dyn_vehicle *v = &f->vehicle;
    const int T = f->threads;
    const int stages = dyn_integrator_stages(f->def.integrator);
    for (int b = thread; b < f->nblocks; b += T) {
        int lo, hi;
        block_range(f, b, &lo, &hi);
        for (int i = lo; i < hi; i++) {
            f->failing[i] = 0;
            if (!f->frozen[i]) {
                control(f, i);
                dyn_stepper_begin(&f->steppers[i], v, &f->states[i], &f->def.env);
            }
        }
    }
    wait_bar(f, thread);
    const int tasks = f->nblocks * DYN_AXIS_COUNT;
    /* Equation tasks skip thread 0 when there are workers, so that the
     * dynamics thread only sums and integrates (as in the thesis). */
    const int eq_threads = T > 1 ? T - 1 : 1;
    const int eq_index = T > 1 ? thread - 1 : thread;
    for (int k = 0; k < stages; k++) {
        if (eq_index >= 0) {
            for (int j = eq_index; j < tasks; j += eq_threads) {
                int lo, hi;
                block_range(f, j / DYN_AXIS_COUNT, &lo, &hi);
                eq_range(f, j % DYN_AXIS_COUNT, lo, hi);
            }
        }
        wait_bar(f, thread);
        for (int b = thread; b < f->nblocks; b += T) {
            int lo, hi;
            block_range(f, b, &lo, &hi);
            stage_range(f, thread, lo, hi, k, stages);
        }
        if (k < stages - 1)
            wait_bar(f, thread);
    }
}

/* The equations this worker owns for the one block, at the current stage. */
static void eq_tasks_one_block(eng_fleet *f, int thread)
{
    const int eq_threads = f->threads - 1;
    for (int axis = thread - 1; axis < DYN_AXIS_COUNT; axis += eq_threads)
        eq_range(f, axis, 0, f->count);
}

/* Thread 0's whole step on the event path. */
static void step_one_block(eng_fleet *f)
{
    const dyn_vehicle *v = &f->vehicle;
    const int stages = dyn_integrator_stages(f->def.integrator);
    int live = 0;
    for (int i = 0; i < f->count; i++) {
        f->failing[i] = 0;
        if (!f->frozen[i]) {
            control(f, i);
            dyn_stepper_begin(&f->steppers[i], v, &f->states[i], &f->def.env);
            live++;
        }
    }
    for (int k = 0; k < stages && live > 0; k++) {
        eng_count_reset(&f->eq_done);
        eng_event_post(&f->kin_ready);
        double t0 = now_s();
        eng_count_wait(&f->eq_done);
        note_wait(f, now_s() - t0);
        live -= stage_range(f, 0, 0, f->count, k, stages);
    }
}

static void step_part(eng_fleet *f, int thread)
{
    if (f->mode == ENG_MODE_EQUATIONS)
        step_equations(f, thread);
    else
        step_blocks(f, thread);
}

static void note_placement(eng_fleet *f, const char *who, const char *where)
{
    pthread_mutex_lock(&f->placement_lock);
    size_t len = strlen(f->placement);
    snprintf(f->placement + len, sizeof f->placement - len, "%s%s %s", len ? "; " : "", who,
             where);
    pthread_mutex_unlock(&f->placement_lock);
}

static void *worker_main(void *arg)
{
    fleet_thread *t = arg;
    eng_fleet *f = t->fleet;
    if (f->def.pin) {
        char why[160], who[32];
        eng_topo_pin_self(f->topo, ENG_ROLE_WORKER, t->index, why, sizeof why);
        snprintf(who, sizeof who, "worker %d", t->index);
        note_placement(f, who, why);
    }
    if (f->event_path) {
        /* Generation 0 is the initial value: only thread 0 posts. */
        uint32_t seen = 0;
        for (;;) {
            seen = eng_event_wait(&f->kin_ready, seen);
            if (atomic_load_explicit(&f->quit, memory_order_acquire))
                break;
            eq_tasks_one_block(f, t->index);
            eng_count_arrive(&f->eq_done);
        }
        return NULL;
    }
    for (;;) {
        eng_barrier_wait(&f->bar); /* step start */
        if (atomic_load_explicit(&f->quit, memory_order_acquire))
            break;
        step_part(f, t->index);
        eng_barrier_wait(&f->bar); /* step end */
    }
    return NULL;
}

/* The measured numbers behind ENG_MODE_AUTO. */
static double measure_serial_step(const eng_fleet *f)
{
    dyn_state s = f->states[0];
    s.nu[0] = 1.5;
    dyn_command c = {{0.1, 0.05, 0, 0, 1000}};
    double t0 = now_s();
    int n = 200;
    for (int i = 0; i < n; i++)
        dyn_step(&f->vehicle, &s, &c, &f->def.env, f->def.dt, f->def.integrator, NULL, NULL,
                 NULL, NULL);
    return (now_s() - t0) / n;
}

static void resolve_mode(eng_fleet *f, const eng_topology *topo)
{
    const eng_fleet_def *d = &f->def;
    int workers = d->workers;
    if (workers < 0)
        workers = topo->cores > 1 ? topo->cores - 1 : 0;
    if (workers > MAX_THREADS - 1)
        workers = MAX_THREADS - 1;
    if (d->mode != ENG_MODE_AUTO) {
        f->mode = d->mode;
        if (f->mode == ENG_MODE_SERIAL)
            workers = 0;
        f->threads = 1 + workers;
        if (workers == 0 && f->mode != ENG_MODE_SERIAL)
            snprintf(f->reason, sizeof f->reason,
                     "%s mode with 0 workers: the calling thread does all the work",
                     eng_mode_name(f->mode));
        else
            snprintf(f->reason, sizeof f->reason, "%s mode as asked, %d thread%s",
                     eng_mode_name(f->mode), f->threads, f->threads == 1 ? "" : "s");
        return;
    }
    /* Auto: one step of the whole fleet serially costs count * c; split
     * over T threads it costs count * c / T plus two barrier rounds. A
     * barrier round here costs ~1-25 us (platform.md); assume 10 us. The
     * equation-worker mode is never chosen automatically: its 2 (rk4: 8+)
     * barrier rounds per vehicle step dwarf a ~1 us step on few cores. */
    const double c = measure_serial_step(f);
    const double serial = c * f->count;
    const int T = 1 + workers;
    const double bar = 10e-6;
    const double parallel = serial / T + 2 * bar;
    if (workers > 0 && parallel < 0.8 * serial) {
        f->mode = ENG_MODE_FLEET;
        f->threads = T;
        snprintf(f->reason, sizeof f->reason,
                 "auto: fleet-parallel on %d threads: a serial step of %d vehicle%s costs %.1f us "
                 "(measured), split it costs ~%.1f us including two ~10 us barrier rounds",
                 T, f->count, f->count == 1 ? "" : "s", serial * 1e6, parallel * 1e6);
    } else {
        f->mode = ENG_MODE_SERIAL;
        f->threads = 1;
        snprintf(f->reason, sizeof f->reason,
                 "auto: serial: a step of %d vehicle%s costs %.1f us (measured), less than "
                 "splitting it over %d thread%s would cost with ~10 us barrier rounds "
                 "(the six equation workers need 2 or more rounds per step)",
                 f->count, f->count == 1 ? "" : "s", serial * 1e6, T, T == 1 ? "" : "s");
    }
}

eng_fleet *eng_fleet_create(const eng_fleet_def *def, eng_error *err)
{
    if (!def->vehicle || def->count < 1 || def->count > MAX_VEHICLES || !(def->dt > 0) ||
        def->integrator < 0 || def->integrator >= DYN_INTEGRATOR_COUNT || def->mode < 0 ||
        def->mode >= ENG_MODE_COUNT || def->workers > MAX_THREADS - 1) {
        snprintf(err->msg, sizeof err->msg,
                 "bad fleet: need a vehicle, 1..%d vehicles (got %d), dt > 0, a known "
                 "integrator and mode, at most %d workers",
                 MAX_VEHICLES, def->count, MAX_THREADS - 1);
        return NULL;
    }
    eng_fleet *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return NULL;
    }
    f->def = *def;
    f->vehicle = *def->vehicle;
    f->count = def->count;
    size_t n = (size_t)def->count;
    f->states = calloc(n, sizeof *f->states);
    f->cmds = calloc(n, sizeof *f->cmds);
    f->forces = calloc(n, sizeof *f->forces);
    f->frozen = calloc(n, 1);
    f->failing = calloc(n, 1);
    f->reasons = calloc(n, sizeof *f->reasons);
    f->fail = calloc(MAX_THREADS, sizeof *f->fail);
    if (!f->states || !f->cmds || !f->forces || !f->frozen || !f->failing || !f->reasons ||
        !f->fail) {
        snprintf(err->msg, sizeof err->msg, "out of memory for %d vehicles", def->count);
        eng_fleet_destroy(f);
        return NULL;
    }
    for (size_t i = 0; i < n; i++)
        f->states[i] = dyn_state_zero();
    pthread_mutex_init(&f->placement_lock, NULL);
    /* hwloc's topology load costs milliseconds: only when it is used (to
     * place threads, or to count cores for the automatic choice). */
    eng_topology topo = {.cores = 1, .pus = 1, .numa = 1};
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    topo.cores = topo.pus = ncpu > 0 ? (int)ncpu : 1;
    if (def->pin || def->mode == ENG_MODE_AUTO) {
        f->topo = eng_topo_create();
        topo = eng_topo_info(f->topo);
    }
    resolve_mode(f, &topo);
    if (f->mode == ENG_MODE_EQUATIONS) {
        f->steppers = calloc(n, sizeof *f->steppers);
        if (!f->steppers) {
            snprintf(err->msg, sizeof err->msg, "out of memory for %d vehicles", def->count);
            eng_fleet_destroy(f);
            return NULL;
        }
    }
    /* Blocks: FLEET splits the vehicles evenly over the threads; EQUATIONS
     * uses blocks of up to 64 vehicles so that 6 x blocks tasks spread over
     * many threads. */
    int block = def->block;
    if (block <= 0) {
        if (f->mode == ENG_MODE_EQUATIONS)
            block = f->count < 64 ? f->count : 64;
        else { /* eight blocks a thread, fine enough to even out unequal
                * cores, of at least 8 vehicles, so that claiming a block
                * (an atomic add another core contends for) stays well
                * below stepping it (0.5 us a vehicle) */
            block = (f->count + 8 * f->threads - 1) / (8 * f->threads);
            if (block < 8)
                block = 8;
        }
    }
    f->block = block;
    f->nblocks = (f->count + block - 1) / block;
    /* Spin only when every thread can have a core of its own, and for up to
     * 200 us: a waiter that gives up and sleeps costs a futex wake and, on
     * these VMs, the host's wake-up of an idle vCPU (10-17 us a barrier
     * measured). With 20 us of spin a 256-vehicle fleet (35 us a thread a
     * step) fell into sleeping whenever one half ran late, and `bench engine`
     * flipped between 1.9x and 1.45x from one run to the next; with 200 us it
     * stays at 1.8-2.0x (bench/README.md, issue 15 item 3). */
    const int spin = f->threads <= topo.cores ? 200000 : 0;
    eng_barrier_init(&f->bar, (uint32_t)f->threads, spin);
    f->event_path = f->mode == ENG_MODE_EQUATIONS && f->nblocks == 1 && f->threads > 1;
    eng_event_init(&f->kin_ready, spin);
    eng_count_init(&f->eq_done, (uint32_t)(f->threads - 1), spin);
    if (def->pin) {
        char why[160];
        f->creator = pthread_self();
        f->creator_saved =
            pthread_getaffinity_np(f->creator, sizeof f->creator_cpus, &f->creator_cpus) == 0;
        eng_topo_pin_self(f->topo, ENG_ROLE_DYNAMICS, 0, why, sizeof why);
        note_placement(f, "dynamics (thread 0)", why);
    }
    f->pool = calloc((size_t)f->threads, sizeof *f->pool);
    if (!f->pool) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        eng_fleet_destroy(f);
        return NULL;
    }
    for (int t = 1; t < f->threads; t++) {
        f->pool[t].fleet = f;
        f->pool[t].index = t;
        if (pthread_create(&f->pool[t].thread, NULL, worker_main, &f->pool[t]) != 0) {
            snprintf(err->msg, sizeof err->msg, "cannot start worker thread %d", t);
            /* Shrink to the threads that started so that the barrier closes
             * with them (they are all waiting for the first round). */
            f->threads = t;
            f->bar.count = (uint32_t)t;
            eng_fleet_destroy(f);
            return NULL;
        }
    }
    if (!def->pin)
        snprintf(f->placement, sizeof f->placement, "unpinned (--pin places threads on cores)");
    return f;
}

void eng_fleet_destroy(eng_fleet *f)
{
    if (!f)
        return;
    if (f->pool && f->threads > 1) {
        atomic_store_explicit(&f->quit, 1, memory_order_release);
        if (f->event_path)
            eng_event_post(&f->kin_ready);
        else
            eng_barrier_wait(&f->bar);
        for (int t = 1; t < f->threads; t++)
            pthread_join(f->pool[t].thread, NULL);
    }
    if (f->reasons)
        for (int i = 0; i < f->count; i++)
            free(f->reasons[i]);
    if (f->fail)
        for (int t = 0; t < MAX_THREADS; t++)
            free(f->fail[t].items);
    if (f->topo)
        eng_topo_destroy(f->topo);
    /* Only on the thread that was pinned (the engine's dynamics thread may
     * have ended: then its binding ended with it). */
    if (f->creator_saved && pthread_equal(f->creator, pthread_self()))
        pthread_setaffinity_np(f->creator, sizeof f->creator_cpus, &f->creator_cpus);
    pthread_mutex_destroy(&f->placement_lock);
    free(f->fail);
    free(f->reasons);
    free(f->failing);
    free(f->frozen);
    free(f->steppers);
    free(f->forces);
    free(f->cmds);
    free(f->states);
    free(f->pool);
    free(f);
}

dyn_state *eng_fleet_states(eng_fleet *f) { return f->states; }
dyn_command *eng_fleet_commands(eng_fleet *f) { return f->cmds; }
const dyn_forces *eng_fleet_forces(const eng_fleet *f) { return f->forces; }
int eng_fleet_count(const eng_fleet *f) { return f->count; }
eng_mode eng_fleet_mode(const eng_fleet *f) { return f->mode; }
int eng_fleet_threads(const eng_fleet *f) { return f->threads; }
const char *eng_fleet_reason(const eng_fleet *f) { return f->reason; }
const char *eng_fleet_placement(const eng_fleet *f) { return f->placement; }

void eng_fleet_placement_copy(const eng_fleet *f, char *buf, size_t size)
{
    /* The lock is the fleet's; copying under it changes nothing observable. */
    pthread_mutex_t *lock = (pthread_mutex_t *)&f->placement_lock;
    pthread_mutex_lock(lock);
    snprintf(buf, size, "%s", f->placement);
    pthread_mutex_unlock(lock);
}
void eng_fleet_set_vehicle(eng_fleet *f, const dyn_vehicle *v) { f->vehicle = *v; }
int eng_fleet_frozen_count(const eng_fleet *f) { return f->frozen_count; }

const char *eng_fleet_frozen_reason(const eng_fleet *f, int i)
{
    return i >= 0 && i < f->count && f->frozen[i] ? f->reasons[i] : NULL;
}

eng_barrier_stats eng_fleet_barrier_stats(const eng_fleet *f)
{
    eng_barrier_stats s = {f->bar_rounds, f->bar_rounds ? f->bar_wait_s / f->bar_rounds : 0,
                           f->bar_wait_max_s};
    return s;
}

int eng_fleet_step(eng_fleet *f)
{
    /* The time a current field is evaluated at, written before any thread
     * steps (the barrier or the event publishes it). */
    f->def.env.t = (double)f->steps * f->def.dt;
    if (f->event_path) {
        step_one_block(f);
    } else {
        atomic_store_explicit(&f->next_block, 0, memory_order_relaxed);
        if (f->threads > 1)
            wait_bar(f, 0); /* release the workers (and publish next_block) */
        step_part(f, 0);
        if (f->threads > 1)
            wait_bar(f, 0); /* all done */
    }
    f->steps++;
    /* Merge the failures in vehicle order (each vehicle fails on one thread). */
    int newly = 0;
    for (int t = 0; t < f->threads; t++) {
        failure_list *l = &f->fail[t];
        for (int k = 0; k < l->count; k++) {
            int i = l->items[k].vehicle;
            if (f->frozen[i])
                continue;
            f->frozen[i] = 1;
            f->reasons[i] = strdup(l->items[k].msg);
            f->frozen_count++;
            newly++;
        }
        l->count = 0;
    }
    return newly;
}

uint64_t eng_fleet_hash(const eng_fleet *f)
{
    uint64_t h = 0;
    for (int i = 0; i < f->count; i++)
        h = dyn_state_hash(&f->states[i], h);
    return h;
}
