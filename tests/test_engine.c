/* SPDX-License-Identifier: MIT
 * Tests of the engine: hand-offs, fleets in every mode, the real-time
 * simulator's lifecycle, commands and recorder, and determinism. These are
 * the threaded tests: CI runs them under ThreadSanitizer. */
#define _GNU_SOURCE /* pthread_getaffinity_np, CPU_SET */
#include "harness.h"
#include "harness_sim.h"

#include "dyn.h"
#include "eng.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ---- queue and triple buffer ------------------------------------------- */

static eng_queue g_queue;

static void *producer_main(void *arg)
{
    long n = *(long *)arg;
    for (long i = 0; i < n; i++) {
        eng_cmd c = {ENG_CMD_ACTUATOR, (int)(i % 5), (double)i, (double)i};
        while (!eng_queue_push(&g_queue, &c)) {
        }
    }
    return NULL;
}

static int test_queue_is_fifo_across_threads(void)
{
    eng_queue_init(&g_queue);
    eng_cmd c = {ENG_CMD_PAUSE, 0, 1, 0}, o;
    for (int i = 0; i < ENG_QUEUE_CAPACITY; i++)
        ENSURE(eng_queue_push(&g_queue, &c));
    ENSURE(!eng_queue_push(&g_queue, &c)); /* full is refused, not overwritten */
    for (int i = 0; i < ENG_QUEUE_CAPACITY; i++) {
        ENSURE(eng_queue_peek(&g_queue, &o));
        eng_queue_pop(&g_queue);
    }
    ENSURE(!eng_queue_peek(&g_queue, &o));
    long n = 200000;
    pthread_t th;
    pthread_create(&th, NULL, producer_main, &n);
    for (long i = 0; i < n;) {
        if (!eng_queue_peek(&g_queue, &o))
            continue;
        ENSURE(o.value == (double)i && o.key == (int)(i % 5));
        eng_queue_pop(&g_queue);
        i++;
    }
    pthread_join(th, NULL);
    return 0;
}

static eng_triple g_triple;
static _Atomic int g_writer_done;

static _Atomic int g_reader_started;

static void *snapshot_writer(void *arg)
{
    long n = *(long *)arg;
    while (!atomic_load(&g_reader_started)) {
    }
    for (long i = 1; i <= n; i++) {
        /* Some work per snapshot, as the dynamics thread has, so that the
         * reader overlaps many writes. */
        volatile double w = 0;
        for (int k = 0; k < 100; k++)
            w += k;
        (void)w; /* the loop is the point (clang: set but not used) */
        eng_snapshot *s = eng_triple_write_slot(&g_triple);
        s->step = (uint64_t)i;
        s->t = (double)i;
        for (int k = 0; k < 16; k++)
            s->hmatrix[k] = (double)i;
        s->state.pos[0] = s->state.pos[2] = (double)i;
        for (int a = 0; a < DYN_AXIS_COUNT; a++)
            for (int p = 0; p < DYN_PART_COUNT; p++)
                s->forces.part[a][p] = (double)i;
        s->forces.tau[5] = (double)i;
        eng_triple_publish(&g_triple);
    }
    atomic_store(&g_writer_done, 1);
    return NULL;
}

/* The reader never sees a torn snapshot and never goes back in time. */
static int test_triple_buffer_never_torn(void)
{
    eng_triple_init(&g_triple);
    atomic_store(&g_writer_done, 0);
    atomic_store(&g_reader_started, 0);
    bool fresh;
    ENSURE(eng_triple_read(&g_triple, &fresh) == NULL);
    long n = 200000;
    pthread_t th;
    pthread_create(&th, NULL, snapshot_writer, &n);
    uint64_t last = 0;
    long reads = 0;
    atomic_store(&g_reader_started, 1);
    for (;;) {
        int done = atomic_load(&g_writer_done);
        const eng_snapshot *s = eng_triple_read(&g_triple, &fresh);
        if (s) {
            double v = (double)s->step;
            for (int k = 0; k < 16; k++)
                ENSURE(s->hmatrix[k] == v);
            ENSURE(s->t == v && s->state.pos[0] == v && s->state.pos[2] == v &&
                   s->forces.tau[5] == v);
            for (int a = 0; a < DYN_AXIS_COUNT; a++)
                for (int p = 0; p < DYN_PART_COUNT; p++)
                    ENSURE(s->forces.part[a][p] == v);
            ENSURE(s->step >= last);
            last = s->step;
            reads += fresh;
        }
        if (done && last == (uint64_t)n)
            break;
        if (done) {
            /* The final publish must be visible to a read after it. */
            s = eng_triple_read(&g_triple, &fresh);
            ENSURE(s && s->step == (uint64_t)n);
            break;
        }
    }
    pthread_join(th, NULL);
    printf("    %ld fresh reads of %ld writes\n", reads, n);
    ENSURE(reads > 1);
    return 0;
}

/* ---- fleets -------------------------------------------------------------- */

static void fleet_init(eng_fleet *f, int bad_vehicle)
{
    dyn_state *s = eng_fleet_states(f);
    dyn_command *c = eng_fleet_commands(f);
    for (int i = 0; i < eng_fleet_count(f); i++) {
        s[i].pos[0] = 10.0 * i;
        s[i].pos[2] = 20 + i % 7;
        s[i].nu[0] = 1.0 + 0.01 * i;
        s[i].act[DYN_ACT_RPM] = 1000 + i;
        c[i].act[DYN_ACT_RUDDER] = (i % 9 - 4) * 4 * DYN_DEG;
        c[i].act[DYN_ACT_STERN] = (i % 5 - 2) * 5 * DYN_DEG;
        c[i].act[DYN_ACT_BOW_PORT] = (i % 3 - 1) * 3 * DYN_DEG;
        c[i].act[DYN_ACT_RPM] = 900 + 7 * i;
    }
    if (bad_vehicle >= 0)
        s[bad_vehicle].nu[0] = 1e160; /* overflows in the forces */
}

/* The reference: every vehicle stepped with dyn_step in a plain loop. */
static uint64_t reference_hash(int count, int steps, double dt)
{
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = test_vehicle();
    d.count = count;
    d.mode = ENG_MODE_SERIAL;
    d.dt = dt;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    fleet_init(f, -1);
    dyn_state *s = eng_fleet_states(f);
    dyn_command *c = eng_fleet_commands(f);
    for (int k = 0; k < steps; k++)
        for (int i = 0; i < count; i++)
            dyn_step(test_vehicle(), &s[i], &c[i], &d.env, dt, DYN_RK4, NULL, NULL, NULL, NULL);
    uint64_t h = eng_fleet_hash(f);
    eng_fleet_destroy(f);
    return h;
}

static int test_fleet_modes_are_bit_identical(void)
{
    const int count = 37, steps = 150;
    const uint64_t ref = reference_hash(count, steps, 0.01);
    static const int workers[] = {0, 1, 2, 3, 6, 12};
    for (int mode = ENG_MODE_SERIAL; mode < ENG_MODE_COUNT; mode++) {
        for (size_t w = 0; w < sizeof workers / sizeof workers[0]; w++) {
            for (int pin = 0; pin < 2; pin++) {
                eng_fleet_def d = eng_fleet_default_def();
                d.vehicle = test_vehicle();
                d.count = count;
                d.mode = (eng_mode)mode;
                d.workers = workers[w];
                d.pin = pin;
                d.block = mode == ENG_MODE_EQUATIONS ? 5 : 0;
                eng_error err;
                eng_fleet *f = eng_fleet_create(&d, &err);
                ENSURE(f != NULL);
                fleet_init(f, -1);
                for (int k = 0; k < steps; k++)
                    ENSURE(eng_fleet_step(f) == 0);
                uint64_t h = eng_fleet_hash(f);
                if (h != ref)
                    fprintf(stderr, "mode %s, %d workers, pin %d: hash %016llx != %016llx\n",
                            eng_mode_name((eng_mode)mode), workers[w], pin,
                            (unsigned long long)h, (unsigned long long)ref);
                ENSURE(h == ref);
                eng_fleet_destroy(f);
            }
        }
    }
    return 0;
}

/* A blow-up freezes that vehicle only; the others go on as if it was not
 * there. */
static int test_fleet_freezes_only_the_vehicle_that_blew_up(void)
{
    const int count = 12;
    for (int mode = ENG_MODE_SERIAL; mode < ENG_MODE_COUNT; mode++) {
        eng_fleet_def d = eng_fleet_default_def();
        d.vehicle = test_vehicle();
        d.count = count;
        d.mode = (eng_mode)mode;
        d.workers = 3;
        eng_error err;
        eng_fleet *f = eng_fleet_create(&d, &err);
        ENSURE(f);
        fleet_init(f, 4);
        dyn_state before = eng_fleet_states(f)[4];
        ENSURE(eng_fleet_step(f) == 1);
        for (int k = 0; k < 20; k++)
            ENSURE(eng_fleet_step(f) == 0);
        ENSURE(eng_fleet_frozen_count(f) == 1);
        ENSURE(eng_fleet_frozen_reason(f, 4) != NULL);
        ENSURE(strstr(eng_fleet_frozen_reason(f, 4), "surge") != NULL);
        ENSURE(eng_fleet_frozen_reason(f, 3) == NULL);
        ENSURE(memcmp(&eng_fleet_states(f)[4], &before, sizeof before) == 0);
        ENSURE(eng_fleet_states(f)[5].pos[0] > 50.0);
        eng_fleet_destroy(f);
    }
    return 0;
}

static int test_auto_mode_explains_itself(void)
{
    int counts[] = {1, 4096};
    for (int k = 0; k < 2; k++) {
        eng_fleet_def d = eng_fleet_default_def();
        d.vehicle = test_vehicle();
        d.count = counts[k];
        eng_error err;
        eng_fleet *f = eng_fleet_create(&d, &err);
        ENSURE(f);
        ENSURE(strncmp(eng_fleet_reason(f), "auto: ", 6) == 0);
        if (counts[k] == 1)
            ENSURE(eng_fleet_mode(f) == ENG_MODE_SERIAL);
        printf("    %d vehicles: %s\n", counts[k], eng_fleet_reason(f));
        eng_fleet_destroy(f);
    }
    eng_fleet_def bad = eng_fleet_default_def();
    bad.vehicle = test_vehicle();
    bad.count = 0;
    eng_error err;
    ENSURE(eng_fleet_create(&bad, &err) == NULL);
    ENSURE(strstr(err.msg, "vehicles") != NULL);
    return 0;
}

/* ---- the simulator ------------------------------------------------------- */

typedef struct hash_hook {
    uint64_t hash;
    uint64_t last_n;
} hash_hook;

static void hook_hash(void *user, uint64_t n, const dyn_state *s)
{
    hash_hook *h = user;
    h->hash = dyn_state_hash(s, h->hash);
    h->last_n = n;
}

static const char *k_tape =
    "# auvsim tape 1\n"
    "init u=1.5 z=20 rpm=1193.662\n"
    "2.0 rudder=15\n"
    "4.0 stern=10 bow=-3\n"
    "7.5 rudder=-15 rpm=1400\n"
    "9.0 stern=-5\n"
    "end 12.0\n";

/* Committed constant: the per-step state hash of k_tape (rk4, dt 0.01) on
 * the default vehicle. Re-bless it (and say why in the commit) only when
 * the physics changes on purpose. */
#define K_TAPE_HASH 0xe90552d3fccd737fULL

static int run_tape_sim(const dyn_tape *tape, eng_mode mode, int workers, bool pin,
                        double scale, uint64_t *hash_out)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = test_vehicle();
    d.fleet.mode = mode;
    d.fleet.workers = workers;
    d.fleet.pin = pin;
    d.init = tape->init;
    d.init_cmd = tape->init_cmd;
    d.tape = tape;
    d.time_scale = scale;
    d.stop_at = dyn_tape_duration(tape);
    hash_hook h = {0, 0};
    d.hook = hook_hash;
    d.hook_user = &h;
    eng_error err;
    eng_sim *s = eng_sim_create(&d, &err);
    ENSURE(s != NULL);
    eng_sim_wait(s);
    ENSURE(eng_sim_finished(s));
    ENSURE(eng_sim_failure(s)[0] == '\0');
    ENSURE(h.last_n == 1200);
    eng_sim_destroy(s);
    *hash_out = h.hash;
    return 0;
}

static int test_sim_tape_runs_are_bit_identical(void)
{
    dyn_tape tape;
    dyn_error derr;
    ENSURE(dyn_tape_parse(k_tape, strlen(k_tape), "k_tape", &tape, &derr) == 0);
    /* The reference: the tape through dyn_step in a plain loop. */
    dyn_state st = tape.init;
    dyn_command cmd = tape.init_cmd;
    dyn_tape_player pl;
    dyn_tape_player_init(&pl, &tape);
    dyn_env env = {.current = {0, 0, 0}};
    uint64_t ref = dyn_state_hash(&st, 0);
    for (int n = 0; n < 1200; n++) {
        dyn_tape_player_advance(&pl, n * 0.01, 0.01, &cmd);
        dyn_step(test_vehicle(), &st, &cmd, &env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL);
        ref = dyn_state_hash(&st, ref);
    }
    printf("    reference per-step hash %016llx\n", (unsigned long long)ref);
    ENSURE(ref == K_TAPE_HASH);
    static const int workers[] = {0, 1, 2, 3, 6, 12};
    for (size_t w = 0; w < sizeof workers / sizeof workers[0]; w++) {
        for (int pin = 0; pin < 2; pin++) {
            uint64_t h;
            eng_mode mode = workers[w] == 0 ? ENG_MODE_SERIAL : ENG_MODE_EQUATIONS;
            if (run_tape_sim(&tape, mode, workers[w], pin, 0, &h))
                return 1;
            ENSURE(h == ref);
        }
    }
    /* Real time at two time scales (fast ones, to keep the test short). */
    static const double scales[] = {40, 100};
    for (int k = 0; k < 2; k++) {
        uint64_t h;
        if (run_tape_sim(&tape, ENG_MODE_EQUATIONS, 6, false, scales[k], &h))
            return 1;
        ENSURE(h == ref);
    }
    dyn_tape_free(&tape);
    return 0;
}

static int test_sim_start_stop_many_times(void)
{
    for (int i = 0; i < 1000; i++) {
        eng_sim_def d = eng_sim_default_def();
        d.fleet.vehicle = test_vehicle();
        d.fleet.mode = i % 3 == 0 ? ENG_MODE_EQUATIONS : ENG_MODE_SERIAL;
        d.fleet.workers = i % 3 == 0 ? 2 : 0;
        d.time_scale = i % 2 ? 0 : 1; /* as fast as possible, or real time */
        d.init.nu[0] = 1.5;
        eng_error err;
        eng_sim *s = eng_sim_create(&d, &err);
        ENSURE(s != NULL);
        eng_sim_destroy(s); /* at once: possibly in the middle of a step */
    }
    return 0;
}

static double monotonic_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Sleep ms milliseconds, the whole of them (nanosleep again after a signal). */
static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* Wait until the simulator has published step `step`: a condition, not a
 * time; the 60 s deadline only stops a broken run (the caller's ENSURE on
 * the step then fails), however loaded the host. */
static void wait_for_step(eng_sim *s, uint64_t step)
{
    const double deadline = monotonic_s() + 60;
    while (monotonic_s() < deadline) {
        const eng_snapshot *sn = eng_sim_snapshot(s, NULL);
        if (sn && sn->step >= step)
            return;
        sleep_ms(1);
    }
}

/* Paused, the simulator takes exactly the single steps it is asked for. */
static int test_sim_pause_and_single_step(void)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = test_vehicle();
    d.fleet.mode = ENG_MODE_SERIAL;
    d.start_paused = true;
    d.init.nu[0] = 1.5;
    eng_error err;
    eng_sim *s = eng_sim_create(&d, &err);
    ENSURE(s);
    eng_cmd step = {ENG_CMD_STEP, 0, 0, -1};
    for (int i = 0; i < 5; i++)
        ENSURE(eng_sim_command(s, &step));
    wait_for_step(s, 5);
    sleep_ms(30); /* a window for a wrongly taken sixth step to show */
    const eng_snapshot *sn = eng_sim_snapshot(s, NULL);
    ENSURE(sn && sn->step == 5 && sn->paused);
    ENSURE_NEAR(sn->t, 0.05, 1e-12);
    /* Resume at as fast as possible, then coefficient edits go through. */
    eng_cmd go[] = {{ENG_CMD_TIME_SCALE, 0, 0, -1},
                    {ENG_CMD_PAUSE, 0, 0, -1},
                    {ENG_CMD_SET_PARAM, DYN_P_Xudot, -0.01, -1},
                    {ENG_CMD_SET_PARAM, DYN_P_W, -5, -1}};
    for (int i = 0; i < 4; i++)
        ENSURE(eng_sim_command(s, &go[i]));
    wait_for_step(s, 1000);
    char msg[256];
    int edits_ok = 0, edits_refused = 0;
    /* both edits' answers, however long a loaded host takes to give them */
    for (const double deadline = monotonic_s() + 60;
         edits_ok + edits_refused < 2 && monotonic_s() < deadline;) {
        while (eng_sim_message(s, msg, sizeof msg)) {
            if (strstr(msg, "re-inverted"))
                edits_ok++;
            if (strstr(msg, "refused"))
                edits_refused++;
        }
        sleep_ms(30);
    }
    ENSURE(edits_ok == 1 && edits_refused == 1);
    eng_sim_destroy(s);
    return 0;
}

/* Commands from the UI, recorded while flying, replay to the same bits. */
static int test_sim_record_and_replay_exactly(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/rec.tape", test_tmp_dir());
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = test_vehicle();
    d.fleet.mode = ENG_MODE_SERIAL;
    d.init = dyn_state_zero();
    d.init.pos[2] = 15;
    d.init.nu[0] = 1.5;
    d.init.act[DYN_ACT_RPM] = 1193.662;
    d.init_cmd.act[DYN_ACT_RPM] = 1193.662;
    d.time_scale = 0;
    d.stop_at = 6.0;
    d.record_path = path;
    d.vehicle_name = "NPS AUV II";
    d.start_paused = true; /* queue the commands before the first step */
    hash_hook h1 = {0, 0};
    d.hook = hook_hash;
    d.hook_user = &h1;
    eng_error err;
    eng_sim *s = eng_sim_create(&d, &err);
    ENSURE(s);
    eng_cmd cmds[] = {{ENG_CMD_PAUSE, 0, 0, -1},
                      {ENG_CMD_ACTUATOR, DYN_ACT_RUDDER, 12 * DYN_DEG, 1.0},
                      {ENG_CMD_ACTUATOR, DYN_ACT_STERN, -7 * DYN_DEG, 2.5},
                      {ENG_CMD_ACTUATOR, DYN_ACT_RPM, 1450, 3.333},
                      {ENG_CMD_ACTUATOR, DYN_ACT_RUDDER, -5 * DYN_DEG, 4.2}};
    for (int i = 0; i < 5; i++)
        ENSURE(eng_sim_command(s, &cmds[i]));
    eng_sim_wait(s);
    ENSURE(eng_sim_failure(s)[0] == '\0');
    eng_sim_destroy(s);

    dyn_tape tape;
    dyn_error derr;
    ENSURE(dyn_tape_load(path, &tape, &derr) == 0);
    ENSURE(tape.event_count == 4);
    ENSURE_NEAR(tape.events[2].t, 3.34, 1e-9); /* 3.333 acts at the step starting at 3.34 */
    eng_sim_def r = eng_sim_default_def();
    r.fleet.vehicle = test_vehicle();
    r.fleet.mode = ENG_MODE_EQUATIONS;
    r.fleet.workers = 3;
    r.init = tape.init;
    r.init_cmd = tape.init_cmd;
    r.tape = &tape;
    r.time_scale = 0;
    r.stop_at = 6.0;
    hash_hook h2 = {0, 0};
    r.hook = hook_hash;
    r.hook_user = &h2;
    s = eng_sim_create(&r, &err);
    ENSURE(s);
    eng_sim_wait(s);
    eng_sim_destroy(s);
    dyn_tape_free(&tape);
    ENSURE(h1.last_n == h2.last_n);
    ENSURE(h1.hash == h2.hash);
    return 0;
}

static int test_sim_reports_a_blow_up(void)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = test_vehicle();
    d.fleet.mode = ENG_MODE_SERIAL;
    d.init.nu[0] = 1e160;
    d.time_scale = 0;
    d.stop_at = 10;
    eng_error err;
    eng_sim *s = eng_sim_create(&d, &err);
    ENSURE(s);
    eng_sim_wait(s);
    ENSURE(strstr(eng_sim_failure(s), "frozen") != NULL);
    ENSURE(strstr(eng_sim_failure(s), "t = 0 s") != NULL);
    eng_sim_destroy(s);
    return 0;
}

typedef struct stall_hook {
    uint64_t at;
    long ms;
} stall_hook;

/* On the dynamics thread: stall once, as a host hiccup would. */
static void hook_stall(void *user, uint64_t n, const dyn_state *s)
{
    (void)s;
    stall_hook *h = user;
    if (n == h->at)
        sleep_ms(h->ms);
}

/* After a stall longer than max_catch_up steps the simulator gives the time
 * up (reported) instead of spiralling; after a shorter one it catches up
 * with nothing slipped. Sim time is exact either way. The hook's stall is
 * the only one the test makes, but a loaded host adds its own: the first
 * case's stall (25 steps) only grows with them, and the second's limit,
 * 1000 steps (10 s) against a 10-step stall, leaves any hiccup short of
 * 9.9 s to be caught up as well, as it should be (with a 60-step limit a
 * 0.7 s pause of the process, SIGSTOP then SIGCONT, slipped 0.7 s and
 * failed the check). */
static int test_sim_stall_catches_up_or_slips(void)
{
    for (int k = 0; k < 2; k++) {
        eng_sim_def d = eng_sim_default_def();
        d.fleet.vehicle = test_vehicle();
        d.fleet.mode = ENG_MODE_SERIAL;
        d.init.nu[0] = 1.5;
        d.time_scale = 1;
        d.stop_at = 0.5;
        d.max_catch_up = k == 0 ? 10 : 1000;
        stall_hook h = {10, k == 0 ? 250 : 100};
        d.hook = hook_stall;
        d.hook_user = &h;
        eng_error err;
        eng_sim *s = eng_sim_create(&d, &err);
        ENSURE(s);
        eng_sim_wait(s);
        const eng_snapshot *sn = eng_sim_snapshot(s, NULL);
        ENSURE(sn && sn->step == 50);
        ENSURE_NEAR(sn->t, 0.5, 1e-12);
        printf("    stall %ld ms, catch-up limit %d steps: late %llu, slipped %.3f s\n", h.ms,
               d.max_catch_up, (unsigned long long)sn->late_steps, sn->slipped_s);
        ENSURE(sn->late_steps >= 1);
        if (k == 0)
            ENSURE(sn->slipped_s > 0.1); /* 25 steps behind > 10: given up */
        else
            ENSURE(sn->slipped_s == 0); /* 10 steps behind < 1000: caught up */
        eng_sim_destroy(s);
    }
    return 0;
}

static int test_topology_and_pinning_do_not_fail(void)
{
    eng_topo *t = eng_topo_create();
    eng_topology info = eng_topo_info(t);
    ENSURE(info.cores >= 1 && info.pus >= info.cores);
    char why[160];
    int core = eng_topo_pin_self(t, ENG_ROLE_RENDER, 0, why, sizeof why);
    ENSURE(core >= -1 && core < info.cores);
    ENSURE(why[0] != '\0');
    printf("    %s; render thread: %s\n", info.desc, why);
    eng_topo_destroy(t);
    return 0;
}

/* A pinned fleet binds its creating thread to core 0 while it lives and
 * gives the thread its binding back when destroyed: otherwise every thread
 * created later (an unpinned fleet's workers) inherits core 0 and shares it
 * (what made `bench engine`'s unpinned rows run on one core after the first
 * pinned one). In a thread of its own, bound to every CPU first. */
static void *pin_restore_main(void *arg)
{
    int *ok = arg;
    cpu_set_t all, during, after;
    CPU_ZERO(&all);
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    for (long c = 0; c < n && c < CPU_SETSIZE; c++)
        CPU_SET((int)c, &all);
    if (pthread_setaffinity_np(pthread_self(), sizeof all, &all) != 0)
        return NULL;
    cpu_set_t before;
    pthread_getaffinity_np(pthread_self(), sizeof before, &before);
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = test_vehicle();
    d.count = 4;
    d.mode = ENG_MODE_FLEET;
    d.workers = 1;
    d.pin = true;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f)
        return NULL;
    eng_fleet_step(f);
    pthread_getaffinity_np(pthread_self(), sizeof during, &during);
    eng_fleet_destroy(f);
    pthread_getaffinity_np(pthread_self(), sizeof after, &after);
    printf("    CPUs of the creating thread: %d before, %d with the pinned fleet, %d after\n",
           CPU_COUNT(&before), CPU_COUNT(&during), CPU_COUNT(&after));
    *ok = CPU_EQUAL(&before, &after) && (n < 2 || CPU_COUNT(&during) <= CPU_COUNT(&before));
    return NULL;
}

static int test_pinned_fleet_gives_the_caller_back(void)
{
    int ok = 0;
    pthread_t t;
    ENSURE(pthread_create(&t, NULL, pin_restore_main, &ok) == 0);
    ENSURE(pthread_join(t, NULL) == 0);
    ENSURE(ok);
    return 0;
}

/* ---- the terrain thread -------------------------------------------------- */

/* A 1025 x 1025 grid of rolling hills at 50 m spacing. */
static int make_hills(ter_grid *g)
{
    if (ter_grid_create(g, 1025, 1025, 50, 50) != TER_OK)
        return -1;
    for (int r = 0; r < g->rows; r++)
        for (int c = 0; c < g->cols; c++)
            g->elev[ter_post_index(g, r, c)] =
                (float)(-200 + 40 * sin(r * 0.05) * cos(c * 0.037));
    ter_grid_finish(g, false);
    return 0;
}

/* Does a drawn triangle of m cover world (x, y)? */
static bool mesh_covers(const eng_terrain_mesh *m, double x, double y)
{
    const double px = x - m->mesh.origin_x, py = y - m->mesh.origin_y;
    for (size_t t = 0; t < m->draw_tris; t++) {
        const ter_vertex *v[3];
        for (int k = 0; k < 3; k++)
            v[k] = &m->mesh.verts[m->draw_index[3 * t + k]];
        double s[3];
        for (int k = 0; k < 3; k++) {
            const ter_vertex *a = v[k], *b = v[(k + 1) % 3];
            s[k] = (b->x - a->x) * (py - a->y) - (b->y - a->y) * (px - a->x);
        }
        if ((s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0))
            return true;
    }
    return false;
}

/* Issue 19 item 11: a camera high up and pitched down (a long orbit
 * distance) sees ground near its nadir that is wider than hfov in azimuth;
 * the culled mesh must still cover the corners of the footprint. */
static int test_terrain_cull_pitched_down(void)
{
    ter_grid g;
    ENSURE(ter_grid_flat(&g, 1025, 1025, 10, 10, 100) == TER_OK);
    eng_terrain_def d = eng_terrain_default_def();
    d.grid = &g;
    d.settings.vtra.horizon = 256;
    d.settings.vtra.levels = 4;
    d.settings.cull = true;
    eng_error err;
    eng_terrain *t = eng_terrain_create(&d, &err);
    ENSURE(t != NULL);
    const double pitch = -50 * DYN_DEG, hfov = 60 * DYN_DEG, vfov = 40 * DYN_DEG, alt = 400;
    eng_observer o = {0, 0, 100 - alt, 0, pitch, hfov, vfov, 20000, 0};
    eng_terrain_set_observer(t, &o);
    eng_terrain_wait_current(t);
    bool fresh;
    const eng_terrain_mesh *m = eng_terrain_acquire(t, &fresh);
    ENSURE(m && m->draw_tris > 0);
    /* The bottom corners of the view: rays F +- ta R - tb U to the floor. */
    const double cp = cos(pitch), sp = sin(pitch), ta = tan(hfov / 2) * 0.95, tb = tan(vfov / 2) * 0.95;
    for (int side = -1; side <= 1; side += 2) {
        /* heading 0: h = north (x), R = east (y); U = (-sp, 0, -cp) */
        const double dx = cp + sp * tb, dy = side * ta, dz = -sp + cp * tb;
        ENSURE(dz > 0); /* it meets the floor */
        const double k = alt / dz;
        ENSURE(mesh_covers(m, o.x + k * dx, o.y + k * dy));
    }
    eng_terrain_destroy(t);
    ter_grid_free(&g);
    return 0;
}

static int test_terrain_thread_builds_for_the_observer(void)
{
    ter_grid g;
    ENSURE(make_hills(&g) == 0);
    eng_terrain_def d = eng_terrain_default_def();
    d.grid = &g;
    d.settings.vtra.horizon = 256;
    d.settings.vtra.levels = 4;
    d.settings.cull = false;
    eng_error err;
    eng_terrain *t = eng_terrain_create(&d, &err);
    ENSURE(t != NULL);
    bool fresh;
    ENSURE(eng_terrain_acquire(t, &fresh) == NULL); /* nothing before an observer */
    eng_observer o = {0, 0, 50, 0, 0, 1.5, 1.0, 20000, 2};
    eng_terrain_set_observer(t, &o);
    eng_terrain_wait_current(t);
    const eng_terrain_mesh *m = eng_terrain_acquire(t, &fresh);
    ENSURE(m && fresh);
    ENSURE(m->mesh.vert_count == (size_t)ter_vtra_formula(256, 4, 1));
    ENSURE(m->draw_tris == m->mesh.tri_count);
    uint64_t g1 = m->generation;
    /* Moving the observer gives a newer mesh centred nearer the new place;
     * the reader keeps its mesh untouched meanwhile. */
    ter_vertex first = m->mesh.verts[0];
    for (int i = 1; i <= 20; i++) {
        o.x = 100.0 * i;
        eng_terrain_set_observer(t, &o);
    }
    ENSURE(memcmp(&first, &m->mesh.verts[0], sizeof first) == 0);
    eng_terrain_wait_current(t);
    m = eng_terrain_acquire(t, &fresh);
    ENSURE(m && fresh && m->generation > g1);
    ENSURE(m->at.x == 2000.0);
    ENSURE(fabs(m->mesh.origin_x - 2000.0) <= 8 * 50 * 2);
    /* New settings: levels 5, culling on. */
    eng_terrain_settings st = d.settings;
    st.vtra.levels = 5;
    st.cull = true;
    eng_terrain_set_settings(t, &st);
    eng_terrain_wait_current(t);
    m = eng_terrain_acquire(t, &fresh);
    ENSURE(m && m->used.vtra.levels == 5);
    ENSURE(m->mesh.vert_count == (size_t)ter_vtra_formula(256, 5, 1));
    ENSURE(m->draw_tris < m->mesh.tri_count); /* a 57 deg view keeps a part */
    ENSURE(m->draw_index != m->mesh.index);
    /* Settings the thesis does not allow are refused with a message. */
    st.vtra.horizon = 300;
    eng_terrain_set_settings(t, &st);
    eng_terrain_wait_current(t);
    char msg[256];
    eng_terrain_error(t, msg, sizeof msg);
    ENSURE(strstr(msg, "horizon 300") != NULL);
    eng_terrain_destroy(t);
    ter_grid_free(&g);
    return 0;
}

/* Auto-resolution: slow frames make the controller add levels (fewer
 * vertices), within the allowed range, and it says what it chose. */
static int test_terrain_thread_auto_resolution(void)
{
    ter_grid g;
    ENSURE(make_hills(&g) == 0);
    eng_terrain_def d = eng_terrain_default_def();
    d.grid = &g;
    d.settings.vtra.horizon = 256;
    d.settings.vtra.levels = 2;
    d.settings.auto_res = true;
    d.auto_params.min_dwell_s = 0; /* react at once, for the test */
    eng_error err;
    eng_terrain *t = eng_terrain_create(&d, &err);
    ENSURE(t);
    eng_observer o = {0, 0, 150, 0, 0, 1.5, 1.0, 20000, 2};
    eng_terrain_set_observer(t, &o);
    int h0, l0, h1, l1;
    eng_terrain_wait_current(t);
    eng_terrain_chosen(t, &h0, &l0);
    for (int i = 0; i < 40; i++) {
        eng_terrain_frame_time(t, 100.0); /* 10 fps: far too slow */
        eng_terrain_wait_current(t);
    }
    eng_terrain_chosen(t, &h1, &l1);
    printf("    auto-resolution: horizon %d levels %d -> horizon %d levels %d\n", h0, l0, h1,
           l1);
    ENSURE(l1 > l0);
    ENSURE(h1 / (1 << (l1 - 1)) >= 4);
    eng_terrain_destroy(t);
    ter_grid_free(&g);
    return 0;
}

const test_case test_engine_cases[] = {
    {"terrain_cull_pitched_down", test_terrain_cull_pitched_down},
    {"terrain_thread_builds_for_the_observer", test_terrain_thread_builds_for_the_observer},
    {"terrain_thread_auto_resolution", test_terrain_thread_auto_resolution},
    {"queue_is_fifo_across_threads", test_queue_is_fifo_across_threads},
    {"triple_buffer_never_torn", test_triple_buffer_never_torn},
    {"fleet_modes_are_bit_identical", test_fleet_modes_are_bit_identical},
    {"fleet_freezes_only_the_vehicle_that_blew_up",
     test_fleet_freezes_only_the_vehicle_that_blew_up},
    {"auto_mode_explains_itself", test_auto_mode_explains_itself},
    {"sim_tape_runs_are_bit_identical", test_sim_tape_runs_are_bit_identical},
    {"sim_start_stop_many_times", test_sim_start_stop_many_times},
    {"sim_pause_and_single_step", test_sim_pause_and_single_step},
    {"sim_record_and_replay_exactly", test_sim_record_and_replay_exactly},
    {"sim_reports_a_blow_up", test_sim_reports_a_blow_up},
    {"sim_stall_catches_up_or_slips", test_sim_stall_catches_up_or_slips},
    {"topology_and_pinning_do_not_fail", test_topology_and_pinning_do_not_fail},
    {"pinned_fleet_gives_the_caller_back", test_pinned_fleet_gives_the_caller_back},
    {NULL, NULL},
};
