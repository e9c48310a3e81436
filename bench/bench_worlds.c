/* SPDX-License-Identifier: MIT
 * auvsim bench worlds: what a step costs in each world (issue 21's table):
 * one vehicle, rk4 at 0.01 s, a straight-then-turning program, in open, sea,
 * pool and bay (far above the floor, and cruising 1.5 m over it). The worlds
 * are measured interleaved, round by round (open sea pool bay ..., open sea
 * ...), and each world's cost is given as the median over rounds of its ratio
 * to the sea's in the same round, with the spread (least and most), so that
 * the machine's drift between rounds cancels. */
#include "bench.h"

#include "dyn.h"
#include "wld.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static volatile double sink;

enum { W_OPEN, W_SEA, W_POOL, W_BAY_FAR, W_BAY_NEAR, W_COUNT };
static const char *const row_names[W_COUNT] = {
    "open", "sea", "pool", "bay, 76 m above the floor", "bay, cruising 1.5 m above it"};

#define ROUNDS 7

/* The program, 20 s from the start and over again: 10 s straight
 * at full rpm, then 10 s of a 15-degree turn (a longer turn spirals down:
 * 2000 s of it took the vehicle from 10 m onto the bay's floor at 86 m). */
#define LEG_STEPS 2000
#define CHUNK_STEPS 1000 /* ~2 ms: bench_time_chunks' unit of disturbance */
typedef struct leg_run {
    const dyn_vehicle *v;
    const dyn_env *env;
    dyn_state s0, s;
    dyn_command c;
    long i;
    double *lowest;
} leg_run;

static void leg_steps(void *p, long n)
{
    leg_run *r = p;
    for (long k = 0; k < n; k++, r->i++) {
        if (r->i % LEG_STEPS == 0) {
            r->s = r->s0;
            r->c.act[DYN_ACT_RUDDER] = 0;
            r->c.act[DYN_ACT_RPM] = 1500;
        } else if (r->i % LEG_STEPS == LEG_STEPS / 2) {
            r->c.act[DYN_ACT_RUDDER] = 15 * DYN_DEG;
        }
        dyn_step(r->v, &r->s, &r->c, r->env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL);
        if (r->s.pos[2] > *r->lowest)
            *r->lowest = r->s.pos[2];
    }
}

/* One sample: n steps of the program timed in chunks, the chunks during
 * which this thread waited for a CPU left out (bench_time_chunks); a
 * sample with fewer than half its steps undisturbed is measured again. */
typedef struct world_sample {
    leg_run run;
    long n;
} world_sample;

static bench_sample world_once(void *p)
{
    world_sample *w = p;
    w->run.s = w->run.s0;
    w->run.c = (dyn_command){{0}};
    w->run.i = 0;
    const bench_chunked t =
        bench_time_chunks(leg_steps, &w->run, w->n, CHUNK_STEPS, BENCH_CHUNK_TOL);
    sink += w->run.s.pos[0];
    const double clean = t.units > 0 ? (double)t.clean_units / (double)t.units : 0;
    return (bench_sample){t.per_unit, 1 - clean, clean < BENCH_CLEAN_SHARE, 1};
}

static bench_sample time_world(const dyn_vehicle *v, const dyn_env *env, dyn_state s0, long n,
                               double *lowest, bench_tally *tally)
{
    world_sample w = {{v, env, s0, s0, {{0}}, 0, lowest}, n};
    return bench_measure(world_once, &w, tally);
}

int bench_worlds(const bench_opts *o)
{
    dyn_vehicle v;
    dyn_error err;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &err) != 0) {
        fprintf(stderr, "auvsim bench worlds: %s\n", err.msg);
        return 1;
    }
    static wld_world w[4];
    const char *names[4] = {"open", "sea", "pool", "bay"};
    char msg[600];
    for (int k = 0; k < 4; k++)
        if (wld_open(&w[k], names[k], &v, NULL, msg, sizeof msg) != 0) {
            fprintf(stderr, "auvsim bench worlds: %s\n", msg);
            for (int j = 0; j < k; j++)
                wld_close(&w[j]);
            return 1;
        }
    /* Starts: 10 m deep (the bay's origin is ~86 m deep); the pool's at its
     * centre 1.2 m deep (the turn brings it near the walls); the near-floor
     * row level 1.5 m above the bay's floor under the origin (the hull's
     * and fins' reach is within 0.4 m of the axis level, so contact points
     * are gathered at every evaluation, nearly never touching). */
    double floor0, n3[3];
    int mat;
    wld_floor(&w[3], 0, 0, &floor0, n3, &mat);
    dyn_state starts[W_COUNT];
    const dyn_env *envs[W_COUNT] = {&w[0].env, &w[1].env, &w[2].env, &w[3].env, &w[3].env};
    for (int k = 0; k < W_COUNT; k++) {
        starts[k] = dyn_state_zero();
        starts[k].pos[2] = k == W_POOL ? 1.2 : k == W_BAY_NEAR ? floor0 - 1.5 : 10;
        starts[k].nu[0] = 1.5;
        starts[k].act[DYN_ACT_RPM] = 1500;
    }
    const long n = o->quick ? 2000 : 200000;
    double us[W_COUNT][ROUNDS], ratio[W_COUNT][ROUNDS], lowest[W_COUNT];
    unsigned char dist[W_COUNT][ROUNDS + 1], bad[W_COUNT][ROUNDS];
    bench_tally tally = {0, 0, 0};
    for (int k = 0; k < W_COUNT; k++)
        lowest[k] = -INFINITY;
    const int rounds = o->quick ? 3 : ROUNDS;
    /* Each round starts with the sea and the next round's sea (or one more
     * at the end) closes it: a world's ratio in a round is its time over
     * the geometric mean of the sea's before and after it, so that a drift
     * within the round cancels to first order. */
    static const int order[W_COUNT] = {W_SEA, W_OPEN, W_POOL, W_BAY_FAR, W_BAY_NEAR};
    for (int r = 0; r < rounds; r++)
        for (int j = 0; j < W_COUNT; j++) {
            const int k = order[j];
            const bench_sample b = time_world(&v, envs[k], starts[k], n, &lowest[k], &tally);
            us[k][r] = 1e6 * b.value;
            dist[k][r] = (unsigned char)b.disturbed;
        }
    const bench_sample last = time_world(&v, envs[W_SEA], starts[W_SEA], n, &lowest[W_SEA], &tally);
    const double sea_after = 1e6 * last.value;
    dist[W_SEA][rounds] = (unsigned char)last.disturbed;
    for (int r = 0; r < rounds; r++) {
        const double sea = bench_bracket(us[W_SEA][r], r + 1 < rounds ? us[W_SEA][r + 1] : sea_after);
        for (int k = 0; k < W_COUNT; k++) {
            ratio[k][r] = k == W_SEA ? 1.0 : us[k][r] / sea;
            bad[k][r] = (unsigned char)(k != W_SEA &&
                                        (dist[k][r] || dist[W_SEA][r] || dist[W_SEA][r + 1]));
        }
    }
    bench_print_header(o, "worlds: the cost of a step in each world (rk4, dt 0.01 s, one vehicle)");
    printf("# %ld steps a world a round (legs of 10 s straight and 10 s turning from the same "
           "start), %d rounds interleaved (sea open pool bay bay, sea ...; x sea: the world's time "
           "over the geometric mean of the sea's before and after it in the round; each sample "
           "timed in chunks of %d steps, those during which this thread waited for a CPU left "
           "out; median over the rounds whose three samples were undisturbed)\n",
           n, rounds, CHUNK_STEPS);
    printf("# deepest the body origin went: bay rows %.1f m and %.1f m (the floor under the "
           "start %.1f m deep)\n",
           lowest[W_BAY_FAR], lowest[W_BAY_NEAR], floor0);
    printf("%-32s %10s %12s %14s %18s %7s\n", "world", "us/step", "steps/s", "x sea (median)",
           "spread (min..max)", "clean");
    /* The CSV goes to a temporary file, renamed when complete. */
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", o->csv_path ? o->csv_path : "");
    FILE *csv = o->csv_path ? fopen(tmp, "w") : NULL;
    if (o->csv_path && !csv) {
        fprintf(stderr, "auvsim bench worlds: cannot write %s\n", o->csv_path);
        for (int k = 0; k < 4; k++)
            wld_close(&w[k]);
        return 1;
    }
    if (csv)
        fprintf(csv, "world,us_per_step,steps_per_s,ratio_to_sea,ratio_min,ratio_max\n");
    for (int k = 0; k < W_COUNT; k++) {
        double a[ROUNDS];
        memcpy(a, us[k], sizeof a);
        const double med_us = bench_median(a, rounds);
        const bench_ratio x = bench_ratio_of(ratio[k], bad[k], rounds);
        printf("%-32s %10.3f %12.0f %14.2f %9.2f..%-8.2f %3d/%-2d%s\n", row_names[k], med_us,
               1e6 / med_us, x.s.median, x.s.min, x.s.max, x.clean, x.rounds,
               x.all_used ? " !" : "");
        if (csv)
            fprintf(csv, "\"%s\",%.4f,%.0f,%.4f,%.4f,%.4f\n", row_names[k], med_us, 1e6 / med_us,
                    x.s.median, x.s.min, x.s.max);
        if (k != W_SEA) {
            char key[80];
            snprintf(key, sizeof key, "worlds/%s", row_names[k]);
            bench_ratio_line(stdout, key, &x);
        }
    }
    printf("# %d samples, %d measured again (fewer than %.0f %% of their steps undisturbed), %d "
           "kept disturbed; clean: rounds undisturbed / all (! : fewer than %d, every round used: "
           "a loaded figure)\n",
           tally.samples, tally.retried, 100 * BENCH_CLEAN_SHARE, tally.disturbed,
           BENCH_MIN_CLEAN);
    int rc = 0;
    if (csv && (fclose(csv) != 0 || rename(tmp, o->csv_path) != 0)) {
        fprintf(stderr, "auvsim bench worlds: cannot write %s\n", o->csv_path);
        remove(tmp);
        rc = 1;
    }
    for (int k = 0; k < 4; k++)
        wld_close(&w[k]);
    return rc;
}
