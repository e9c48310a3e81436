/* SPDX-License-Identifier: MIT
 * The embedding API (api/auvsim.h) from C, linked against libauvsim.so as
 * a user links it: bad use gets a status and a message and never a crash;
 * snapshots restart exactly and refuse what is not theirs; pacing sleeps;
 * forces and contacts are those of the dynamics. */
#include "auvsim.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int failures, checks;

#define CHECK(cond, ...)                                                                 \
    do {                                                                                 \
        checks++;                                                                        \
        if (!(cond)) {                                                                   \
            failures++;                                                                  \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                  \
            printf(__VA_ARGS__);                                                         \
            printf("\n");                                                                \
        }                                                                                \
    } while (0)

/* Text into a new temporary file named from the template path (its
 * XXXXXX replaced): 0, or -1 with a message when it cannot be made. */
static int write_temp(char *path, const char *text)
{
    const int fd = mkstemp(path);
    if (fd < 0) {
        fprintf(stderr, "mkstemp %s: %s\n", path, strerror(errno));
        return -1;
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        fprintf(stderr, "fdopen %s: %s\n", path, strerror(errno));
        close(fd);
        remove(path);
        return -1;
    }
    const int written = fputs(text, f) >= 0;
    const int closed = fclose(f) == 0;
    if (!written || !closed) {
        fprintf(stderr, "writing %s failed\n", path);
        remove(path);
        return -1;
    }
    return 0;
}

/* A call that must fail with `code` and leave a message in the sim. */
#define EXPECT(sim, code, call)                                                          \
    do {                                                                                 \
        auv_status st_ = (call);                                                         \
        CHECK(st_ == (code), "%s: got %s, expected %s", #call, auv_status_name(st_),     \
              auv_status_name(code));                                                    \
        if (sim)                                                                         \
            CHECK(auv_sim_error(sim)[0] != '\0', "%s: no message", #call);               \
    } while (0)

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static auv_sim *make(const char *world, int count, double dt)
{
    auv_config cfg;
    auv_config_init(&cfg, sizeof cfg);
    cfg.world = world;
    cfg.count = count;
    cfg.dt = dt;
    auv_sim *sim = NULL;
    auv_error err;
    if (auv_sim_create(&cfg, &sim, &err) != AUV_OK) {
        printf("FAIL: cannot create a %s sim: %s\n", world, err.msg);
        exit(1);
    }
    return sim;
}

static void test_null_handles(void)
{
    auv_state s;
    auv_forces f;
    auv_contact c[4];
    auv_timing tm;
    double cmd[AUV_COMMAND_LEN] = {0};
    int kept;
    size_t w;
    char buf[64];
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_state(NULL, 0, &s, sizeof s));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_states(NULL, &s, 1, sizeof s));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_set_state(NULL, 0, &s, sizeof s));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_set_command(NULL, 0, cmd, AUV_COMMAND_LEN));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_set_commands(NULL, cmd, AUV_COMMAND_LEN));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_command(NULL, 0, cmd, AUV_COMMAND_LEN));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_limits(NULL, cmd, AUV_COMMAND_LEN));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_step(NULL, 1));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_step_to(NULL, 1));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_set_time_scale(NULL, 1));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_timing(NULL, &tm, sizeof tm));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_forces(NULL, 0, &f, sizeof f));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_contacts(NULL, 0, c, 4, sizeof c[0], &kept, NULL));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_snapshot_save(NULL, buf, sizeof buf, &w));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_snapshot_load(NULL, buf, sizeof buf));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_save(NULL, "x"));
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_load(NULL, "x"));
    EXPECT(NULL, AUV_ERR_NULL, auv_config_init(NULL, sizeof(auv_config)));
    CHECK(strcmp(auv_sim_error(NULL), "sim is NULL") == 0, "auv_sim_error(NULL)");
    CHECK(auv_sim_count(NULL) == 0 && auv_sim_dt(NULL) == 0 && auv_sim_time(NULL) == 0 &&
              auv_sim_snapshot_size(NULL) == 0,
          "getters of NULL");
    auv_sim_destroy(NULL);
    auv_tape_free(NULL);
    auv_quat_from_euler(0, 0, 0, NULL);
    CHECK(auv_axis_name(6) == NULL && auv_part_name(-1) == NULL &&
              auv_actuator_name(5) == NULL && auv_material_name(99) == NULL &&
              auv_feature_name(8) == NULL && strcmp(auv_part_name(6), "constraints and contact") == 0,
          "names out of range are NULL");
    CHECK(strcmp(auv_status_name((auv_status)99), "unknown status") == 0, "status 99");

    auv_sim *sim = make("open", 1, 0.01);
    EXPECT(sim, AUV_ERR_NULL, auv_sim_state(sim, 0, NULL, sizeof s));
    EXPECT(sim, AUV_ERR_NULL, auv_sim_set_command(sim, 0, NULL, AUV_COMMAND_LEN));
    EXPECT(sim, AUV_ERR_NULL, auv_sim_contacts(sim, 0, NULL, 4, sizeof c[0], &kept, NULL));
    EXPECT(sim, AUV_ERR_NULL, auv_sim_snapshot_save(sim, NULL, 10, &w));
    EXPECT(sim, AUV_ERR_NULL, auv_sim_save(sim, NULL));
    CHECK(auv_sim_state(sim, 0, &s, sizeof s) == AUV_OK && auv_sim_error(sim)[0] == '\0',
          "a successful call clears the message");
    auv_sim_destroy(sim);
}

static void test_sizes_and_ranges(void)
{
    auv_config cfg;
    CHECK(auv_config_init(&cfg, sizeof cfg - 8) == AUV_ERR_SIZE, "config_init size");
    auv_config_init(&cfg, sizeof cfg);
    cfg.size = 12;
    auv_sim *sim = (auv_sim *)&cfg; /* must be overwritten with NULL */
    auv_error err = {0};
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_SIZE && sim == NULL && err.msg[0],
          "a config of another size: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.count = 0;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT, "count 0: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.dt = NAN;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT, "dt NaN: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.world = "pool";
    cfg.dt = 0.5;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT && strstr(err.msg, "pool"),
          "dt too large for the pool: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.integrator = "leapfrog";
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT, "integrator: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.current[1] = INFINITY;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_NONFINITE, "current inf: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.time_scale = 0.001;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT, "time scale: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.workers = -7;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_ARGUMENT, "workers: %s", err.msg);
    auv_config_init(&cfg, sizeof cfg);
    cfg.world = "terrain:/nonexistent/grid.asc";
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_FILE, "terrain file: %s", err.msg);
    CHECK(auv_sim_create(NULL, &sim, &err) == AUV_ERR_NULL, "NULL config");

    /* A vehicle file with an error: "file:line: message". */
    char path[] = "/tmp/auvsim_api_badXXXXXX";
    CHECK(write_temp(path, "#define L 5.3\n#define W oops\n") == 0, "a temporary file");
    auv_config_init(&cfg, sizeof cfg);
    cfg.vehicle = path;
    CHECK(auv_sim_create(&cfg, &sim, &err) == AUV_ERR_PARSE && strstr(err.msg, path) &&
              strstr(err.msg, ":2:"),
          "a bad vehicle file: %s", err.msg);
    remove(path);

    sim = make("open", 2, 0.01);
    auv_state s;
    double cmd[AUV_COMMAND_LEN] = {0.1, 0, 0, 0, 500};
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_state(sim, 0, &s, sizeof s - 1));
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_states(sim, &s, 1, sizeof s));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_state(sim, 2, &s, sizeof s));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_state(sim, -1, &s, sizeof s));
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_set_command(sim, 0, cmd, 4));
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_set_commands(sim, cmd, AUV_COMMAND_LEN));
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_limits(sim, cmd, 3));
    auv_forces fo;
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_forces(sim, 0, &fo, sizeof fo / 2));
    auv_contact c[4];
    int kept;
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_contacts(sim, 0, c, 4, sizeof c[0] + 8, &kept, NULL));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_contacts(sim, 0, c, -1, sizeof c[0], &kept, NULL));

    /* NaN commands are refused and change nothing. */
    CHECK(auv_sim_set_command(sim, 1, cmd, AUV_COMMAND_LEN) == AUV_OK, "set command");
    double nan_cmd[AUV_COMMAND_LEN] = {0, 0, 0, NAN, 500};
    EXPECT(sim, AUV_ERR_NONFINITE, auv_sim_set_command(sim, 1, nan_cmd, AUV_COMMAND_LEN));
    CHECK(strstr(auv_sim_error(sim), "bow_stbd") != NULL, "names the actuator: %s",
          auv_sim_error(sim));
    double back[AUV_COMMAND_LEN];
    auv_sim_command(sim, 1, back, AUV_COMMAND_LEN);
    CHECK(memcmp(back, cmd, sizeof cmd) == 0, "a NaN command leaves the command as it was");
    double both[2 * AUV_COMMAND_LEN] = {0, 0, 0, 0, 100, 0, 0, 0, 0, INFINITY};
    EXPECT(sim, AUV_ERR_NONFINITE, auv_sim_set_commands(sim, both, 2 * AUV_COMMAND_LEN));
    CHECK(strstr(auv_sim_error(sim), "vehicle 1") != NULL, "names the vehicle");

    /* States: finite and a unit quaternion. */
    auv_sim_state(sim, 0, &s, sizeof s);
    s.quat[0] = 2;
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_set_state(sim, 0, &s, sizeof s));
    s.quat[0] = 1;
    s.nu[2] = NAN;
    EXPECT(sim, AUV_ERR_NONFINITE, auv_sim_set_state(sim, 0, &s, sizeof s));

    /* Stepping: negative counts, the past, off the step grid. */
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_step(sim, -1));
    CHECK(auv_sim_step_to(sim, 0.5) == AUV_OK && auv_sim_steps(sim) == 50, "step_to 0.5 s");
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_step_to(sim, 0.2));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_step_to(sim, 0.505));
    EXPECT(sim, AUV_ERR_NONFINITE, auv_sim_step_to(sim, NAN));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_set_time_scale(sim, 5000));
    CHECK(auv_sim_steps(sim) == 50, "refused steps took none");
    auv_sim_destroy(sim);
}

static void test_blow_up(void)
{
    auv_sim *sim = make("open", 2, 0.01);
    auv_state s;
    auv_sim_state(sim, 1, &s, sizeof s);
    const size_t n = auv_sim_snapshot_size(sim);
    unsigned char *good = malloc(n);
    size_t w;
    CHECK(auv_sim_snapshot_save(sim, good, n, &w) == AUV_OK && w == n, "snapshot at t = 0");
    s.nu[0] = 1e200; /* finite, but its square is not */
    CHECK(auv_sim_set_state(sim, 1, &s, sizeof s) == AUV_OK, "a huge speed is accepted");
    EXPECT(sim, AUV_ERR_BLOWN_UP, auv_sim_step(sim, 10));
    CHECK(strstr(auv_sim_error(sim), "vehicle 1") != NULL, "the blow-up names the vehicle: %s",
          auv_sim_error(sim));
    CHECK(auv_sim_steps(sim) == 1, "the step that blew up was the last one taken");
    auv_state after;
    auv_sim_state(sim, 1, &after, sizeof after);
    CHECK(after.nu[0] == 1e200, "the blown-up vehicle is left as it was");
    EXPECT(sim, AUV_ERR_BLOWN_UP, auv_sim_step(sim, 1));
    unsigned char *buf = malloc(n);
    EXPECT(sim, AUV_ERR_BLOWN_UP, auv_sim_snapshot_save(sim, buf, n, &w));
    CHECK(auv_sim_snapshot_load(sim, good, n) == AUV_OK, "a snapshot loads after a blow-up");
    CHECK(auv_sim_step(sim, 100) == AUV_OK && auv_sim_steps(sim) == 100,
          "and the sim steps again: %s", auv_sim_error(sim));
    free(buf);
    free(good);
    auv_sim_destroy(sim);
}

static void fly(auv_sim *sim, int steps)
{
    for (int k = 0; k < steps; k++) {
        const double t = auv_sim_time(sim);
        double cmd[AUV_COMMAND_LEN] = {0.3 * sin(0.5 * t), -0.1, 0.05, 0.05, 1000};
        for (int i = 0; i < auv_sim_count(sim); i++)
            auv_sim_set_command(sim, i, cmd, AUV_COMMAND_LEN);
        auv_sim_step(sim, 1);
    }
}

static void test_snapshots(void)
{
    auv_sim *a = make("sea", 4, 0.01);
    fly(a, 300);
    const size_t n = auv_sim_snapshot_size(a);
    unsigned char *half = malloc(n), *end_a = malloc(n), *end_b = malloc(n), *small = malloc(8);
    size_t w;
    EXPECT(a, AUV_ERR_SIZE, auv_sim_snapshot_save(a, small, 8, &w));
    auv_sim_snapshot_save(a, half, n, &w);
    fly(a, 300);
    auv_sim_snapshot_save(a, end_a, n, &w);

    auv_sim *b = make("sea", 4, 0.01);
    CHECK(auv_sim_snapshot_load(b, half, n) == AUV_OK, "load: %s", auv_sim_error(b));
    fly(b, 300);
    auv_sim_snapshot_save(b, end_b, n, &w);
    CHECK(memcmp(end_a, end_b, n) == 0, "restored run continues byte-identically");

    /* Refusals leave the sim as it was. */
    unsigned char *bad = malloc(n);
    memcpy(bad, half, n);
    bad[8] = 7; /* format 7 */
    EXPECT(b, AUV_ERR_SNAPSHOT_VERSION, auv_sim_snapshot_load(b, bad, n));
    memcpy(bad, half, n);
    bad[17] = '9'; /* "0.1.0" -> "09..." */
    EXPECT(b, AUV_ERR_SNAPSHOT_VERSION, auv_sim_snapshot_load(b, bad, n));
    memcpy(bad, half, n);
    bad[100] ^= 1;
    EXPECT(b, AUV_ERR_SNAPSHOT, auv_sim_snapshot_load(b, bad, n));
    CHECK(strstr(auv_sim_error(b), "checksum") != NULL, "a flipped bit: %s", auv_sim_error(b));
    EXPECT(b, AUV_ERR_SNAPSHOT, auv_sim_snapshot_load(b, half, n - 1));
    EXPECT(b, AUV_ERR_SNAPSHOT, auv_sim_snapshot_load(b, half, 3));
    auv_sim_snapshot_save(b, bad, n, &w);
    CHECK(memcmp(bad, end_b, n) == 0, "refused snapshots changed nothing");

    auv_sim *other_dt = make("sea", 4, 0.02);
    EXPECT(other_dt, AUV_ERR_SNAPSHOT, auv_sim_snapshot_load(other_dt, half, n));
    CHECK(strstr(auv_sim_error(other_dt), "dt") != NULL, "dt differs: %s",
          auv_sim_error(other_dt));
    auv_sim *other_world = make("pool", 4, 0.01);
    EXPECT(other_world, AUV_ERR_SNAPSHOT, auv_sim_snapshot_load(other_world, half, n));
    CHECK(strstr(auv_sim_error(other_world), "world") != NULL, "world differs: %s",
          auv_sim_error(other_world));

    /* Files: a failed save leaves nothing; a saved file loads. */
    char dir[] = "/tmp/auvsim_api_snapXXXXXX";
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    char path[256], missing[300];
    snprintf(path, sizeof path, "%s/run.snap", dir);
    snprintf(missing, sizeof missing, "%s/no/such/dir.snap", dir);
    EXPECT(a, AUV_ERR_FILE, auv_sim_save(a, missing));
    EXPECT(a, AUV_ERR_FILE, auv_sim_load(a, missing));
    CHECK(auv_sim_save(a, path) == AUV_OK, "save: %s", auv_sim_error(a));
    CHECK(auv_sim_load(b, path) == AUV_OK, "load: %s", auv_sim_error(b));
    auv_sim_snapshot_save(b, bad, n, &w);
    CHECK(memcmp(bad, end_a, n) == 0, "a snapshot file round-trips");
    remove(path);
    rmdir(dir);
    free(bad);
    free(half);
    free(end_a);
    free(end_b);
    free(small);
    auv_sim_destroy(a);
    auv_sim_destroy(b);
    auv_sim_destroy(other_dt);
    auv_sim_destroy(other_world);
}

static void test_forces_contacts(void)
{
    auv_sim *sim = make("pool", 1, 0.01);
    /* Sit the vehicle 0.1 m into the pool floor: a concrete contact. */
    auv_state s;
    auv_sim_state(sim, 0, &s, sizeof s);
    s.pos[2] = 2.4384 - 0.2 + 0.1;
    auv_sim_set_state(sim, 0, &s, sizeof s);
    auv_contact c[4];
    int kept = -1, total = -1;
    CHECK(auv_sim_contacts(sim, 0, c, 4, sizeof c[0], &kept, &total) == AUV_OK,
          "contacts: %s", auv_sim_error(sim));
    CHECK(kept >= 1 && total >= kept, "a vehicle in the floor touches it (kept %d, total %d)",
          kept, total);
    if (kept >= 1)
        CHECK(strcmp(auv_material_name(c[0].material), "concrete") == 0 && c[0].depth > 0 &&
                  c[0].normal[2] < 0,
              "the pool floor: %s, depth %g, normal z %g", auv_material_name(c[0].material),
              c[0].depth, c[0].normal[2]);
    CHECK(auv_sim_contacts(sim, 0, NULL, 0, sizeof c[0], &kept, NULL) == AUV_OK && kept == 0,
          "max 0 writes nothing");
    auv_forces f;
    CHECK(auv_sim_forces(sim, 0, &f, sizeof f) == AUV_OK, "forces");
    CHECK(f.part[2][6] < 0, "the floor pushes the vehicle up (heave constraint %g N)",
          f.part[2][6]);
    double sum = 0;
    for (int p = 0; p < AUV_PARTS; p++)
        sum += f.part[2][p];
    CHECK(sum == f.tau[2], "tau is the sum of its parts in part order");
    auv_sim_destroy(sim);
}

static void test_pacing_and_tape(void)
{
    auv_sim *sim = make("open", 1, 0.01);
    CHECK(auv_sim_set_time_scale(sim, 1) == AUV_OK, "real time");
    const double t0 = now_s();
    auv_sim_step(sim, 20);
    /* Only a lower bound: 20 paced steps of 10 ms cannot end before
     * 190 ms (the first is due at once). How much later is the machine's. */
    CHECK(now_s() - t0 >= 0.19, "20 real-time steps of 10 ms took %.3f s", now_s() - t0);
    auv_timing tm;
    CHECK(auv_sim_timing(sim, &tm, sizeof tm) == AUV_OK && tm.time_scale == 1, "timing");
    auv_sim_set_time_scale(sim, 0);
    auv_sim_destroy(sim);

    auv_tape *tape = (auv_tape *)&tm;
    auv_error err;
    CHECK(auv_tape_load("/nonexistent.tape", &tape, &err) == AUV_ERR_FILE && tape == NULL,
          "a missing tape: %s", err.msg);
    char path[] = "/tmp/auvsim_api_tapeXXXXXX";
    CHECK(write_temp(path, "init u=1.5\n1 rudder=10\n0.5 rudder=3\n") == 0, "a temporary file");
    FILE *f;
    CHECK(auv_tape_load(path, &tape, &err) == AUV_ERR_PARSE && strstr(err.msg, ":3:"),
          "a tape going back in time: %s", err.msg);
    f = fopen(path, "w");
    fputs("init u=1.5 rpm=500\n1 rudder=10\nend 4\n", f);
    fclose(f);
    CHECK(auv_tape_load(path, &tape, &err) == AUV_OK, "a tape: %s", err.msg);
    auv_state s;
    double cmd[AUV_COMMAND_LEN];
    CHECK(auv_tape_init(tape, &s, sizeof s, cmd, AUV_COMMAND_LEN) == AUV_OK && s.nu[0] == 1.5 &&
              cmd[4] == 500,
          "the init line");
    double t, v;
    int key;
    CHECK(auv_tape_event_count(tape) == 1 && auv_tape_event(tape, 0, &t, &key, &v) == AUV_OK &&
              t == 1 && key == 0 && fabs(v - 10 * (3.14159265358979323846 / 180)) < 1e-15,
          "the event (degrees in the file, radians here)");
    CHECK(auv_tape_event(tape, 1, &t, &key, &v) == AUV_ERR_ARGUMENT, "event 1 of 1");
    CHECK(auv_tape_init(tape, &s, 3, cmd, AUV_COMMAND_LEN) == AUV_ERR_SIZE, "tape init size");
    CHECK(auv_tape_duration(tape) == 4, "the end line");
    auv_tape_free(tape);
    remove(path);
}

/* Actuator faults: the tape's fault lines, the library's holds over the
 * commands, bad use refused, snapshots carrying them (format 2) and
 * restarting exactly; a sim without faults still writes format 1. */
static void test_faults(void)
{
    char path[] = "/tmp/auvsim_api_faultsXXXXXX";
    CHECK(write_temp(path, "init u=1.5 rpm=1000\n2 fault kind=stern_jam angle=8\n3 rudder=5\n"
                           "3 fault kind=prop_limit fraction=0.25\nend 6\n") == 0,
          "a temporary file");
    auv_tape *tape = NULL;
    auv_error err;
    CHECK(auv_tape_load(path, &tape, &err) == AUV_OK, "a fault tape: %s", err.msg);
    remove(path);
    double t, v;
    int kind;
    CHECK(auv_tape_fault_count(tape) == 2 && auv_tape_fault_count(NULL) == 0, "two fault lines");
    CHECK(auv_tape_fault(tape, 0, &t, &kind, &v) == AUV_OK && t == 2 &&
              kind == AUV_FAULT_STERN_JAM && v == 8 * (3.14159265358979323846 / 180),
          "fault 0: %g %d %g", t, kind, v);
    CHECK(auv_tape_fault(tape, 1, &t, &kind, &v) == AUV_OK && t == 3 &&
              kind == AUV_FAULT_PROP_LIMIT && v == 0.25,
          "fault 1");
    CHECK(auv_tape_fault(tape, 2, &t, &kind, &v) == AUV_ERR_ARGUMENT, "fault 2 of 2");
    CHECK(auv_tape_fault(tape, 0, NULL, &kind, &v) == AUV_ERR_NULL, "NULL t");
    auv_tape_free(tape);
    CHECK(strcmp(auv_fault_kind_name(AUV_FAULT_BOW_LOST), "bow_lost") == 0 &&
              auv_fault_kind_name(AUV_FAULT_KINDS) == NULL && auv_fault_kind_name(-1) == NULL,
          "fault kind names");

    auv_sim *sim = make("open", 2, 0.01);
    auv_faults fs;
    EXPECT(NULL, AUV_ERR_NULL, auv_sim_fault(NULL, 0, AUV_FAULT_PROP_LOST, 0));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_fault(sim, 2, AUV_FAULT_PROP_LOST, 0));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_fault(sim, 0, AUV_FAULT_KINDS, 0));
    EXPECT(sim, AUV_ERR_NONFINITE, auv_sim_fault(sim, 0, AUV_FAULT_RUDDER_JAM, NAN));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_fault(sim, 0, AUV_FAULT_RUDDER_JAM, 1.6));
    EXPECT(sim, AUV_ERR_ARGUMENT, auv_sim_fault(sim, 0, AUV_FAULT_PROP_LIMIT, 1));
    EXPECT(sim, AUV_ERR_SIZE, auv_sim_faults(sim, 0, &fs, sizeof fs - 8));
    EXPECT(sim, AUV_ERR_NULL, auv_sim_faults(sim, 0, NULL, sizeof fs));
    CHECK(auv_sim_faults(sim, 1, &fs, sizeof fs) == AUV_OK && fs.struck == 0 &&
              fs.rpm_fraction == 1,
          "no faults yet");
    const size_t plain = auv_sim_snapshot_size(sim);
    double cmd[AUV_COMMAND_LEN] = {0.1, -0.2, 0.05, 0.05, 1000};
    CHECK(auv_sim_set_commands(sim, (double[]){0.1, -0.2, 0.05, 0.05, 1000, 0.1, -0.2, 0.05,
                                               0.05, 1000},
                               2 * AUV_COMMAND_LEN) == AUV_OK,
          "commands");
    CHECK(auv_sim_fault(sim, 1, AUV_FAULT_STERN_JAM, 0.1) == AUV_OK &&
              auv_sim_fault(sim, 1, AUV_FAULT_PROP_LIMIT, 0.25) == AUV_OK,
          "two faults on vehicle 1: %s", auv_sim_error(sim));
    double limits[AUV_COMMAND_LEN];
    auv_sim_limits(sim, limits, AUV_COMMAND_LEN);
    auv_sim_step(sim, 50);
    CHECK(auv_sim_set_command(sim, 1, cmd, AUV_COMMAND_LEN) == AUV_OK, "a new command");
    auv_sim_step(sim, 1);
    double c0[AUV_COMMAND_LEN], c1[AUV_COMMAND_LEN];
    auv_sim_command(sim, 0, c0, AUV_COMMAND_LEN);
    auv_sim_command(sim, 1, c1, AUV_COMMAND_LEN);
    CHECK(c0[1] == -0.2 && c0[4] == 1000, "vehicle 0 has no fault");
    CHECK(c1[1] == 0.1 && c1[0] == 0.1 && c1[4] == 0.25 * limits[4],
          "vehicle 1: the stern held at 0.1 rad (%g), rpm at a quarter of %g (%g)", c1[1],
          limits[4], c1[4]);
    CHECK(auv_sim_faults(sim, 1, &fs, sizeof fs) == AUV_OK &&
              fs.struck == (1u << AUV_FAULT_STERN_JAM | 1u << AUV_FAULT_PROP_LIMIT) &&
              fs.count == 2 && fs.held == 1u << 1 && fs.hold[1] == 0.1 && fs.rpm_fraction == 0.25,
          "auv_sim_faults");
    const size_t with = auv_sim_snapshot_size(sim);
    CHECK(with > plain, "a snapshot with faults is bigger (%zu, %zu)", with, plain);
    unsigned char *snap = malloc(with), *end1 = malloc(with), *end2 = malloc(with);
    size_t w = 0;
    CHECK(auv_sim_snapshot_save(sim, snap, with, &w) == AUV_OK && w == with, "save");
    uint32_t format;
    memcpy(&format, snap + 8, 4);
    CHECK(format == 2, "format 2 with faults (%u)", format);
    auv_sim_step(sim, 100);
    auv_sim_snapshot_save(sim, end1, with, &w);
    CHECK(auv_sim_clear_faults(sim, 1) == AUV_OK && auv_sim_faults(sim, 1, &fs, sizeof fs) ==
              AUV_OK && fs.struck == 0,
          "repaired");
    CHECK(auv_sim_snapshot_load(sim, snap, with) == AUV_OK, "load: %s", auv_sim_error(sim));
    CHECK(auv_sim_faults(sim, 1, &fs, sizeof fs) == AUV_OK && fs.count == 2, "faults restored");
    auv_sim_step(sim, 100);
    auv_sim_snapshot_save(sim, end2, with, &w);
    CHECK(memcmp(end1, end2, with) == 0, "the restart with faults is byte-identical");
    free(snap);
    free(end1);
    free(end2);
    auv_sim_destroy(sim);
    sim = make("open", 2, 0.01);
    unsigned char buf[4096];
    CHECK(auv_sim_snapshot_save(sim, buf, sizeof buf, &w) == AUV_OK && w == plain, "plain size");
    memcpy(&format, buf + 8, 4);
    CHECK(format == AUV_SNAPSHOT_FORMAT, "format 1 without faults");
    auv_sim_destroy(sim);
}

/* A recorded mission flight's sensor_fault lines (docs/tapes.md, "Faults"):
 * read in file order with their kinds and rates (compass_drift's deg/s as
 * rad/s), apart from the fault lines; bad use refused. */
static void test_sensor_faults(void)
{
    char path[] = "/tmp/auvsim_api_sensorXXXXXX";
    if (write_temp(path, "init u=1.5\n2 rudder=3\n4.5 sensor_fault kind=depth_dropout\n"
                         "4.5 fault kind=prop_lost\n6 sensor_fault kind=compass_drift "
                         "rate=-0.5\nend 9\n") != 0) {
        CHECK(0, "a temporary file");
        return;
    }
    auv_tape *tape = NULL;
    auv_error err;
    CHECK(auv_tape_load(path, &tape, &err) == AUV_OK, "a sensor fault tape: %s", err.msg);
    remove(path);
    if (!tape)
        return;
    CHECK(auv_tape_sensor_fault_count(tape) == 2 && auv_tape_sensor_fault_count(NULL) == 0,
          "two sensor_fault lines (%d)", auv_tape_sensor_fault_count(tape));
    CHECK(auv_tape_fault_count(tape) == 1, "and one fault line");
    double t = -1, v = -1;
    int kind = -1;
    CHECK(auv_tape_sensor_fault(tape, 0, &t, &kind, &v) == AUV_OK && t == 4.5 &&
              kind == AUV_SENSOR_FAULT_DEPTH_DROPOUT && v == 0,
          "line 0: %g %d %g", t, kind, v);
    CHECK(auv_tape_sensor_fault(tape, 1, &t, &kind, &v) == AUV_OK && t == 6 &&
              kind == AUV_SENSOR_FAULT_COMPASS_DRIFT && v == -0.5 * (3.14159265358979323846 / 180.0),
          "line 1: %g %d %.17g", t, kind, v);
    CHECK(auv_tape_sensor_fault(tape, 2, &t, &kind, &v) == AUV_ERR_ARGUMENT &&
              auv_tape_sensor_fault(tape, -1, &t, &kind, &v) == AUV_ERR_ARGUMENT,
          "out of range");
    CHECK(auv_tape_sensor_fault(NULL, 0, &t, &kind, &v) == AUV_ERR_NULL &&
              auv_tape_sensor_fault(tape, 0, NULL, &kind, &v) == AUV_ERR_NULL,
          "NULL refused");
    CHECK(strcmp(auv_sensor_fault_kind_name(AUV_SENSOR_FAULT_DEPTH_DROPOUT), "depth_dropout") == 0 &&
              strcmp(auv_sensor_fault_kind_name(AUV_SENSOR_FAULT_SONAR_DROPOUT), "sonar_dropout") == 0 &&
              auv_sensor_fault_kind_name(AUV_SENSOR_FAULT_KINDS) == NULL &&
              auv_sensor_fault_kind_name(-1) == NULL,
          "the kinds' names");
    auv_tape_free(tape);
}

int main(void)
{
    printf("auvsim library %s (header %d.%d.%d)\n", auv_version(), AUV_VERSION_MAJOR,
           AUV_VERSION_MINOR, AUV_VERSION_PATCH);
    test_null_handles();
    test_sizes_and_ranges();
    test_blow_up();
    test_snapshots();
    test_forces_contacts();
    test_pacing_and_tape();
    test_faults();
    test_sensor_faults();
    printf("%d checks, %d failed\n", checks, failures);
    return failures ? 1 : 0;
}
