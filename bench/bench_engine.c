/* SPDX-License-Identifier: MIT
 * auvsim bench engine: fleets of vehicles stepped serially, by the six
 * equation workers and by fleet blocks, pinned and unpinned; the barrier's
 * cost; and whether the six-worker mode holds 1 kHz real time for one
 * vehicle, and at what CPU cost. */
#include "fio.h"
#include "bench.h"

#include "dyn.h"
#include "eng.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void fleet_init(eng_fleet *f)
{
    dyn_state *s = eng_fleet_states(f);
    dyn_command *c = eng_fleet_commands(f);
    for (int i = 0; i < eng_fleet_count(f); i++) {
        s[i].pos[0] = 10.0 * i;
        s[i].pos[2] = 20;
        s[i].nu[0] = 1.5;
        s[i].act[DYN_ACT_RPM] = 1193.662;
        c[i].act[DYN_ACT_RUDDER] = (i % 9 - 4) * 4 * DYN_DEG;
        c[i].act[DYN_ACT_STERN] = (i % 5 - 2) * 4 * DYN_DEG;
        c[i].act[DYN_ACT_RPM] = 1193.662;
    }
}

/* One sample: a fresh fleet (its threads started, arrays touched by one
 * warm-up step), `steps` steps timed, the fleet destroyed, so that every
 * sample of a configuration starts from the same state and no idle fleet's
 * threads run beside the one measured. */
typedef struct sample {
    double us_per_step; /* one step of the whole fleet */
    double bar_us;      /* mean barrier round seen by the coordinator */
    int threads;
    int ok;
} sample;

typedef struct config {
    eng_mode mode;
    bool pin;
    int workers;
} config;

static eng_fleet *fleet_make(const dyn_vehicle *v, int count, const config *c)
{
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.count = count;
    d.mode = c->mode;
    d.workers = c->workers;
    d.pin = c->pin;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f) {
        fprintf(stderr, "bench engine: %s\n", err.msg);
        return NULL;
    }
    fleet_init(f);
    eng_fleet_step(f); /* warm up: first touches of the arrays */
    return f;
}

static sample measure_once(const dyn_vehicle *v, int count, const config *c, long steps)
{
    sample r = {0, 0, 0, 0};
    eng_fleet *f = fleet_make(v, count, c);
    if (!f)
        return r;
    double t0 = bench_now();
    for (long i = 0; i < steps; i++)
        eng_fleet_step(f);
    r.us_per_step = (bench_now() - t0) / (double)steps * 1e6;
    r.bar_us = eng_fleet_barrier_stats(f).mean_wait_s * 1e6;
    r.threads = eng_fleet_threads(f);
    r.ok = 1;
    eng_fleet_destroy(f);
    return r;
}

/* Steps per sample so that one sample takes about `seconds`. */
static long steps_for(const dyn_vehicle *v, int count, const config *c, double seconds)
{
    eng_fleet *f = fleet_make(v, count, c);
    if (!f)
        return 0;
    double t0 = bench_now();
    eng_fleet_step(f);
    double one = bench_now() - t0;
    eng_fleet_destroy(f);
    long steps = (long)(seconds / (one > 1e-7 ? one : 1e-7));
    return steps < 1 ? 1 : (steps > 200000 ? 200000 : steps);
}

#define CONFIGS 5

/* The fleet table for `count` vehicles: every configuration once per round
 * (serial, equations, equations pinned, fleet, fleet pinned; then again),
 * each round's speed-up against that round's serial time, the median and
 * spread of those. */
static void fleet_rows(const dyn_vehicle *v, int count, int fleet_workers, int rounds,
                       double budget, FILE *csv)
{
    const config cfg[CONFIGS] = {{ENG_MODE_SERIAL, false, 0},
                                 {ENG_MODE_EQUATIONS, false, 6},
                                 {ENG_MODE_EQUATIONS, true, 6},
                                 {ENG_MODE_FLEET, false, fleet_workers},
                                 {ENG_MODE_FLEET, true, fleet_workers}};
    long steps[CONFIGS];
    for (int c = 0; c < CONFIGS; c++) {
        double b = budget;
        if (cfg[c].mode == ENG_MODE_EQUATIONS && count >= 4096)
            b = budget * 2;
        steps[c] = steps_for(v, count, &cfg[c], b / rounds);
    }
    static sample smp[CONFIGS][BENCH_MAX_ROUNDS];
    for (int r = 0; r < rounds; r++)
        for (int c = 0; c < CONFIGS; c++)
            smp[c][r] = steps[c] > 0 ? measure_once(v, count, &cfg[c], steps[c]) : (sample){0};
    for (int c = 0; c < CONFIGS; c++) {
        double us[BENCH_MAX_ROUNDS], bar[BENCH_MAX_ROUNDS], ratio[BENCH_MAX_ROUNDS];
        int n = 0;
        for (int r = 0; r < rounds; r++) {
            if (!smp[c][r].ok || !smp[0][r].ok)
                continue;
            us[n] = smp[c][r].us_per_step;
            bar[n] = smp[c][r].bar_us;
            ratio[n] = smp[0][r].us_per_step / smp[c][r].us_per_step;
            n++;
        }
        if (n == 0)
            continue;
        const bench_spread t = bench_spread_of(us, n), b = bench_spread_of(bar, n);
        const bench_spread sp = bench_spread_of(ratio, n);
        printf("%8d %-10s %4s %7d %12.2f %16.0f %12.2f %8.2fx %6.1f%%\n", count,
               eng_mode_name(cfg[c].mode), cfg[c].pin ? "yes" : "no", smp[c][0].threads,
               t.median, count / (t.median * 1e-6), b.median, sp.median, sp.pct);
        if (csv)
            fprintf(csv, "fleet,%s,%d,%d,%d,%d,%.4f,%.0f,%.4f,%.4f,%.4f,%.4f,%d\n",
                    eng_mode_name(cfg[c].mode), count, cfg[c].workers, cfg[c].pin,
                    smp[c][0].threads, t.median, count / (t.median * 1e-6), b.median, sp.median,
                    sp.min, sp.max, n);
    }
}

/* One vehicle at 1 kHz, real time, for `seconds`: CPU time used (all
 * threads) as a fraction of one core, and the steps that ran late. */
static void realtime(const dyn_vehicle *v, eng_mode mode, int workers, double seconds,
                     FILE *csv)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = v;
    d.fleet.mode = mode;
    d.fleet.workers = workers;
    d.fleet.dt = 0.001;
    d.init.nu[0] = 1.5;
    d.init.pos[2] = 20;
    d.init.act[DYN_ACT_RPM] = 1193.662;
    d.init_cmd.act[DYN_ACT_RPM] = 1193.662;
    d.init_cmd.act[DYN_ACT_RUDDER] = 10 * DYN_DEG;
    d.time_scale = 1;
    d.stop_at = seconds;
    eng_error err;
    double c0 = cpu_now(), w0 = bench_now();
    eng_sim *s = eng_sim_create(&d, &err);
    if (!s) {
        fprintf(stderr, "bench engine: %s\n", err.msg);
        return;
    }
    eng_sim_wait(s);
    double wall = bench_now() - w0, cpu = cpu_now() - c0;
    const eng_snapshot *sn = eng_sim_snapshot(s, NULL);
    unsigned long long steps = sn ? (unsigned long long)sn->step : 0;
    unsigned long long late = sn ? (unsigned long long)sn->late_steps : 0;
    double slipped = sn ? sn->slipped_s : 0;
    printf("%-24s %8d %10llu %12.3f %10llu %10.4f %12.1f%%\n", eng_mode_name(mode), workers,
           steps, wall, late, slipped, 100 * cpu / wall);
    if (csv)
        fprintf(csv, "realtime,%s,1,%d,%llu,%.4f,%llu,%.4f,%.2f\n", eng_mode_name(mode), workers,
                steps, wall, late, slipped, 100 * cpu / wall);
    eng_sim_destroy(s);
}

int bench_engine(const bench_opts *o)
{
    static dyn_vehicle v;
    dyn_error derr;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &derr) != 0) {
        fprintf(stderr, "%s\n", derr.msg);
        return 1;
    }
    FILE *csv = NULL;
    fio_file csv_out = {0}; /* renamed into place when the benchmark finished */
    if (o->csv_path) {
        csv = fio_open(&csv_out, o->csv_path) == 0 ? csv_out.f : NULL;
        if (!csv) {
            perror(o->csv_path);
            return 1;
        }
        fprintf(csv, "table,mode,vehicles,workers,pinned,threads,us_per_step,"
                     "vehicle_steps_per_s,barrier_us,speedup,speedup_min,speedup_max,rounds\n");
    }
    eng_topo *topo = eng_topo_create();
    eng_topology info = eng_topo_info(topo);
    eng_topo_destroy(topo);
    int fleet_workers = info.cores > 1 ? info.cores - 1 : 1;
    bench_print_header(o, "auvsim bench engine: fleet stepping (rk4, dt 0.01 s)");
    printf("# %s; fleet mode uses %d worker%s plus the caller, the equation mode 6 workers\n",
           info.desc, fleet_workers, fleet_workers == 1 ? "" : "s");
    static const int full_counts[] = {1, 16, 256, 4096, 65536};
    static const int quick_counts[] = {1, 16, 256};
    const int *counts = o->quick ? quick_counts : full_counts;
    const int ncounts = o->quick ? 3 : 5;
    const double budget = o->quick ? 0.05 : 1.0;
    const int rounds = o->quick ? 3 : 7;
    printf("# %d rounds interleaved per fleet size (serial, equations, equations pinned, fleet, "
           "fleet pinned; again): us/step and barrier us are medians over the rounds, speed-up "
           "the median of each round's serial/mode ratio, spread half its range\n\n",
           rounds);
    printf("%8s %-10s %4s %7s %12s %16s %12s %9s %7s\n", "vehicles", "mode", "pin", "threads",
           "us/step", "vehicle-steps/s", "barrier us", "speed-up", "spread");
    for (int c = 0; c < ncounts; c++)
        fleet_rows(&v, counts[c], fleet_workers, rounds, budget, csv);
    printf("\nbarrier us: mean time the stepping thread waits per round (serial mode has none).\n"
           "Rounds per rk4 step: equation mode with one block of vehicles (up to 64) 4 (stage\n"
           "events), with more blocks 10 (barriers); fleet mode 2.\n");

    const double secs = o->quick ? 0.3 : 3.0;
    printf("\nreal time: one vehicle at 1 kHz (dt 0.001 s) for %.1f s\n", secs);
    printf("%-24s %8s %10s %12s %10s %10s %13s\n", "mode", "workers", "steps", "wall s",
           "late", "slipped s", "CPU of 1 core");
    if (csv)
        fprintf(csv, "table,mode,vehicles,workers,steps,wall_s,late_steps,slipped_s,"
                     "cpu_percent_of_one_core\n");
    realtime(&v, ENG_MODE_SERIAL, 0, secs, csv);
    realtime(&v, ENG_MODE_EQUATIONS, 6, secs, csv);
    if (csv && fio_commit(&csv_out) != 0) {
        perror(o->csv_path);
        return 1;
    }
    return 0;
}
