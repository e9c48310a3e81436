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

/* One sample: a fresh fleet (its threads started, then warmed up for
 * WARM_S of steps so that its threads are running, its arrays touched and
 * the CPU's clock settled), `steps` steps timed, the fleet destroyed, so
 * that every sample of a configuration starts from the same state and no
 * idle fleet's threads run beside the one measured. */
typedef struct sample {
    double us_per_step; /* one step of the whole fleet */
    double bar_us;      /* mean barrier round seen by the coordinator */
    double others;      /* other processes' share of a core during the timed steps */
    int threads;
    int ok;
} sample;

typedef struct config {
    eng_mode mode;
    bool pin;
    int workers;
} config;

#define WARM_S 0.03     /* s of warm-up steps before timing */
#define SAMPLE_S 0.25   /* s a sample is timed for (at least MIN_STEPS steps) */
#define MIN_STEPS 3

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
    const double t0 = bench_now();
    do
        eng_fleet_step(f); /* warm up */
    while (bench_now() - t0 < WARM_S);
    return f;
}

static sample measure_once(const dyn_vehicle *v, int count, const config *c, long steps)
{
    sample r = {0, 0, 0, 0, 0};
    eng_fleet *f = fleet_make(v, count, c);
    if (!f)
        return r;
    const eng_barrier_stats b0 = eng_fleet_barrier_stats(f);
    bench_probe probe;
    bench_probe_start(&probe);
    double t0 = bench_now();
    for (long i = 0; i < steps; i++)
        eng_fleet_step(f);
    r.us_per_step = (bench_now() - t0) / (double)steps * 1e6;
    r.others = bench_probe_others(&probe);
    const eng_barrier_stats b1 = eng_fleet_barrier_stats(f);
    const double rounds = (double)(b1.rounds - b0.rounds);
    r.bar_us = rounds > 0 ? (b1.mean_wait_s * (double)b1.rounds -
                             b0.mean_wait_s * (double)b0.rounds) / rounds * 1e6
                          : 0;
    r.threads = eng_fleet_threads(f);
    r.ok = 1;
    eng_fleet_destroy(f);
    return r;
}

/* A sample measured again (up to BENCH_RETRIES times) while other
 * processes took more than BENCH_BUSY_LIMIT of a core during it; the least
 * disturbed is kept. *retried counts the extra samples. */
static sample measure(const dyn_vehicle *v, int count, const config *c, long steps,
                      int *retried)
{
    sample best = measure_once(v, count, c, steps);
    /* A machine busy all along (more retries than samples so far in the
     * row) gains nothing from more: the spread and `others` say so. */
    if (*retried > 8 * BENCH_RETRIES)
        return best;
    for (int k = 0; k < BENCH_RETRIES && best.ok && best.others > BENCH_BUSY_LIMIT; k++) {
        const sample again = measure_once(v, count, c, steps);
        (*retried)++;
        if (again.ok && again.others < best.others)
            best = again;
    }
    return best;
}

/* Steps per sample so that one sample takes about `seconds` (at least
 * MIN_STEPS), from the median of five warmed-up steps. */
static long steps_for(const dyn_vehicle *v, int count, const config *c, double seconds)
{
    eng_fleet *f = fleet_make(v, count, c);
    if (!f)
        return 0;
    double one[5];
    for (int k = 0; k < 5; k++) {
        double t0 = bench_now();
        eng_fleet_step(f);
        one[k] = bench_now() - t0;
    }
    eng_fleet_destroy(f);
    const double m = bench_median(one, 5);
    long steps = (long)(seconds / (m > 1e-7 ? m : 1e-7));
    return steps < MIN_STEPS ? MIN_STEPS : (steps > 2000000 ? 2000000 : steps);
}

#define CONFIGS 5

/* The fleet table for `count` vehicles. Each round runs serial before and
 * after every other configuration (S E S Ep S F S Fp, and the next round's
 * first S closes the last bracket): a mode's speed-up in a round is the
 * geometric mean of the two serial samples around it over its own time, so
 * that the machine's drift within a round cancels; the figure is the median
 * of the rounds' speed-ups with its spread. */
static void fleet_rows(const dyn_vehicle *v, int count, int fleet_workers, int rounds,
                       double sample_s, FILE *csv)
{
    const config cfg[CONFIGS] = {{ENG_MODE_SERIAL, false, 0},
                                 {ENG_MODE_EQUATIONS, false, 6},
                                 {ENG_MODE_EQUATIONS, true, 6},
                                 {ENG_MODE_FLEET, false, fleet_workers},
                                 {ENG_MODE_FLEET, true, fleet_workers}};
    long steps[CONFIGS];
    for (int c = 0; c < CONFIGS; c++)
        steps[c] = steps_for(v, count, &cfg[c], sample_s);
    /* ser[r][k]: serial sample k of round r (k = 0 before mode 1, k = c - 1
     * before mode c); ser[rounds][0] closes the last round. */
    static sample ser[BENCH_MAX_ROUNDS + 1][CONFIGS - 1];
    static sample smp[CONFIGS][BENCH_MAX_ROUNDS];
    int retried = 0, samples = 0;
    for (int r = 0; r < rounds; r++)
        for (int c = 1; c < CONFIGS; c++) {
            ser[r][c - 1] = steps[0] > 0 ? measure(v, count, &cfg[0], steps[0], &retried)
                                         : (sample){0};
            smp[c][r] = steps[c] > 0 ? measure(v, count, &cfg[c], steps[c], &retried)
                                     : (sample){0};
            samples += 2;
        }
    ser[rounds][0] = steps[0] > 0 ? measure(v, count, &cfg[0], steps[0], &retried)
                                  : (sample){0};
    samples++;
    for (int c = 0; c < CONFIGS; c++) {
        double us[BENCH_MAX_ROUNDS * CONFIGS], bar[BENCH_MAX_ROUNDS * CONFIGS];
        double ratio[BENCH_MAX_ROUNDS], oth[BENCH_MAX_ROUNDS * CONFIGS];
        int n = 0, nr = 0;
        for (int r = 0; r < rounds; r++) {
            if (c == 0) {
                /* Every serial sample of the round (the ratio is 1). */
                for (int k = 0; k < CONFIGS - 1; k++)
                    if (ser[r][k].ok) {
                        us[n] = ser[r][k].us_per_step;
                        bar[n] = 0;
                        oth[n] = ser[r][k].others;
                        n++;
                    }
                ratio[nr++] = 1;
                continue;
            }
            const sample *before = &ser[r][c - 1];
            const sample *after = c < CONFIGS - 1 ? &ser[r][c] : &ser[r + 1][0];
            if (!smp[c][r].ok || !before->ok || !after->ok)
                continue;
            us[n] = smp[c][r].us_per_step;
            bar[n] = smp[c][r].bar_us;
            oth[n] = smp[c][r].others;
            n++;
            ratio[nr++] =
                bench_bracket(before->us_per_step, after->us_per_step) / smp[c][r].us_per_step;
        }
        if (n == 0 || nr == 0)
            continue;
        const bench_spread t = bench_spread_of(us, n < BENCH_MAX_ROUNDS ? n : BENCH_MAX_ROUNDS);
        const bench_spread b = bench_spread_of(bar, n < BENCH_MAX_ROUNDS ? n : BENCH_MAX_ROUNDS);
        const bench_spread o = bench_spread_of(oth, n < BENCH_MAX_ROUNDS ? n : BENCH_MAX_ROUNDS);
        const bench_spread sp = bench_spread_of(ratio, nr);
        const int threads = c == 0 ? ser[0][0].threads : smp[c][0].threads;
        printf("%8d %-10s %4s %7d %12.2f %16.0f %12.2f %8.2fx %6.1f%% %5.2f..%-5.2f %6.2f\n",
               count, eng_mode_name(cfg[c].mode), cfg[c].pin ? "yes" : "no", threads, t.median,
               count / (t.median * 1e-6), b.median, sp.median, sp.pct, sp.min, sp.max,
               o.median);
        if (csv)
            fprintf(csv, "fleet,%s,%d,%d,%d,%d,%.4f,%.0f,%.4f,%.4f,%.4f,%.4f,%d,%.3f\n",
                    eng_mode_name(cfg[c].mode), count, cfg[c].workers, cfg[c].pin, threads,
                    t.median, count / (t.median * 1e-6), b.median, sp.median, sp.min, sp.max,
                    nr, o.median);
    }
    printf("%8s %d samples, %d measured again (others above %.2f core)\n", "", samples, retried,
           BENCH_BUSY_LIMIT);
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
                     "vehicle_steps_per_s,barrier_us,speedup,speedup_min,speedup_max,rounds,"
                     "others_cores\n");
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
    const double sample_s = o->quick ? 0.005 : SAMPLE_S;
    const int rounds = o->quick ? 3 : 7;
    printf("# %d rounds per fleet size, serial around every mode (S E S Ep S F S Fp, S): each "
           "sample a fresh fleet, %.0f ms of warm-up steps, then >= %d steps timed for about "
           "%.2f s; us/step and barrier us medians over the samples, speed-up the median over "
           "the rounds of (geometric mean of the serial samples before and after) / mode, "
           "spread half the rounds' range (least..most); others: the median share of a core "
           "other processes used during the samples (a sample above %.2f is measured again, "
           "up to %d times)\n",
           rounds, WARM_S * 1e3, MIN_STEPS, sample_s, BENCH_BUSY_LIMIT, BENCH_RETRIES);
    printf("# placement: with --pin the caller is core 0 and fleet worker k core k mod %d (one "
           "PU each, hwloc); an unpinned fleet's threads are the kernel's to place\n\n",
           info.cores);
    printf("%8s %-10s %4s %7s %12s %16s %12s %9s %7s %12s %6s\n", "vehicles", "mode", "pin",
           "threads", "us/step", "vehicle-steps/s", "barrier us", "speed-up", "spread",
           "least..most", "others");
    for (int c = 0; c < ncounts; c++)
        fleet_rows(&v, counts[c], fleet_workers, rounds, sample_s, csv);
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
