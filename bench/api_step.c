/* SPDX-License-Identifier: MIT
 * auvsim-api-bench: the cost of a step through the C embedding API
 * (api/auvsim.h), the C side of bench/api_bench.py's table.
 *
 * Rows (rk4, dt 0.01 s, open world, one core, serial):
 *   c_step_n       one auv_sim_step(sim, N) call: the library's own loop
 *   c_loop         per step: auv_sim_set_command + auv_sim_step(sim, 1) +
 *                  auv_sim_state, as a C controller calls it
 *   c_fleet100     100 vehicles per step: auv_sim_set_commands + step +
 *                  auv_sim_states; microseconds per vehicle-step
 * Prints "name us_per_step wait" lines, the best of `repeats` runs; wait
 * is the best run's run delay (the time this thread was runnable but
 * waiting for a CPU, /proc/thread-self/schedstat) over its wall time, so
 * that bench/api_bench.py can leave out a round another process disturbed.
 *
 * usage: auvsim-api-bench [STEPS [REPEATS]] */
#include "auvsim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* This thread's run delay so far, s (-1 where the kernel has none). */
static double run_delay_s(void)
{
    FILE *f = fopen("/proc/thread-self/schedstat", "r");
    if (!f)
        return -1;
    unsigned long long run = 0, delay = 0;
    const int got = fscanf(f, "%llu %llu", &run, &delay);
    fclose(f);
    return got == 2 ? (double)delay * 1e-9 : -1;
}

/* One row's timed part: wall s, and the run delay over it as a share. */
typedef struct timed {
    double t0, w0;
} timed;

static timed timed_start(void)
{
    timed t;
    t.w0 = run_delay_s();
    t.t0 = now_s();
    return t;
}

static double timed_end(const timed *t, double *wait)
{
    const double dt = now_s() - t->t0, w1 = run_delay_s();
    *wait = t->w0 >= 0 && w1 >= 0 && dt > 0 ? (w1 - t->w0) / dt : 0;
    return dt;
}

static auv_sim *make(int count)
{
    auv_config cfg;
    auv_config_init(&cfg, sizeof cfg);
    cfg.count = count;
    auv_sim *sim;
    auv_error err;
    if (auv_sim_create(&cfg, &sim, &err) != AUV_OK) {
        fprintf(stderr, "auvsim-api-bench: %s\n", err.msg);
        exit(1);
    }
    /* Under way, turning and diving: every force term is exercised. */
    auv_state s;
    for (int i = 0; i < count; i++) {
        auv_sim_state(sim, i, &s, sizeof s);
        s.pos[2] = 20;
        s.nu[0] = 1.5;
        s.act[4] = 1193.662;
        auv_sim_set_state(sim, i, &s, sizeof s);
    }
    return sim;
}

static double bench_step_n(long n, double *wait)
{
    auv_sim *sim = make(1);
    const double cmd[AUV_COMMAND_LEN] = {0.1, 0.05, 0, 0, 1193.662};
    auv_sim_set_command(sim, 0, cmd, AUV_COMMAND_LEN);
    const timed t = timed_start();
    if (auv_sim_step(sim, n) != AUV_OK)
        fprintf(stderr, "auvsim-api-bench: %s\n", auv_sim_error(sim));
    const double dt = timed_end(&t, wait);
    auv_sim_destroy(sim);
    return dt / (double)n;
}

static double bench_loop(long n, double *wait)
{
    auv_sim *sim = make(1);
    auv_state s;
    double cmd[AUV_COMMAND_LEN] = {0, 0.05, 0, 0, 1193.662};
    double sink = 0;
    const timed t = timed_start();
    for (long k = 0; k < n; k++) {
        cmd[0] = k & 1024 ? 0.1 : -0.1;
        auv_sim_set_command(sim, 0, cmd, AUV_COMMAND_LEN);
        auv_sim_step(sim, 1);
        auv_sim_state(sim, 0, &s, sizeof s);
        sink += s.pos[2];
    }
    const double dt = timed_end(&t, wait);
    auv_sim_destroy(sim);
    if (!isfinite(sink))
        fprintf(stderr, "auvsim-api-bench: the run blew up\n");
    return dt / (double)n;
}

static double bench_fleet(long n, int count, double *wait)
{
    auv_sim *sim = make(count);
    auv_state *s = malloc((size_t)count * sizeof *s);
    double *cmds = malloc((size_t)count * AUV_COMMAND_LEN * sizeof *cmds);
    for (int i = 0; i < count * AUV_COMMAND_LEN; i++)
        cmds[i] = i % AUV_COMMAND_LEN == 4 ? 1193.662 : 0.05;
    const long steps = n / count > 10 ? n / count : 10;
    const timed t = timed_start();
    for (long k = 0; k < steps; k++) {
        auv_sim_set_commands(sim, cmds, (size_t)count * AUV_COMMAND_LEN);
        auv_sim_step(sim, 1);
        auv_sim_states(sim, s, count, sizeof *s);
    }
    const double dt = timed_end(&t, wait);
    free(s);
    free(cmds);
    auv_sim_destroy(sim);
    return dt / (double)(steps * count);
}

int main(int argc, char **argv)
{
    const long n = argc > 1 ? atol(argv[1]) : 200000;
    const int repeats = argc > 2 ? atoi(argv[2]) : 5;
    if (n <= 0 || repeats <= 0) {
        fprintf(stderr, "usage: auvsim-api-bench [STEPS [REPEATS]]\n");
        return 2;
    }
    double best[3] = {1e9, 1e9, 1e9}, best_wait[3] = {0, 0, 0};
    for (int r = 0; r < repeats; r++) {
        double w[3];
        const double v[3] = {bench_step_n(n, &w[0]), bench_loop(n, &w[1]),
                             bench_fleet(n, 100, &w[2])};
        for (int i = 0; i < 3; i++)
            if (v[i] < best[i]) {
                best[i] = v[i];
                best_wait[i] = w[i];
            }
    }
    printf("c_step_n %.6f %.4f\nc_loop %.6f %.4f\nc_fleet100 %.6f %.4f\n", best[0] * 1e6,
           best_wait[0], best[1] * 1e6, best_wait[1], best[2] * 1e6, best_wait[2]);
    return 0;
}
