/* SPDX-License-Identifier: MIT
 * auvsim bench engine: fleets of vehicles stepped serially, by the six
 * equation workers and by fleet blocks, pinned and unpinned; the barrier's
 * cost; and whether the six-worker mode holds 1 kHz real time for one
 * vehicle, and at what CPU cost. */
#define _GNU_SOURCE /* sched_getcpu, pthread_setaffinity_np: the serial side's core */
#include "fio.h"
#include "bench.h"

#include "dyn.h"
#include "eng.h"

#include <math.h>
#include <pthread.h>
#include <sched.h>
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
    double wait;        /* our threads' run delay during the timed steps, cores */
    double clean;       /* share of its steps timed in undisturbed chunks */
    int threads;
    int cpu;            /* the core the caller ran on (start and end alike), or -1 */
    int disturbed;      /* bench_disturbed: someone else held a core it needed */
    int ok;
} sample;

typedef struct config {
    eng_mode mode;
    bool pin;
    int workers;
} config;

#define WARM_S 0.03     /* s of warm-up steps before timing */
#define QUICK_SAMPLE_S 0.05 /* --quick: shorter samples, fewer rounds */
#define SAMPLE_S 0.15   /* s a sample is timed for (at least MIN_STEPS steps) */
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

#define CHUNK_S 0.002 /* s a chunk of steps lasts (bench_time_chunks) */

/* Binds the calling thread to `core` (saving its mask in `saved`): 1 if
 * it was bound. */
static int pin_self(int core, cpu_set_t *saved)
{
    if (pthread_getaffinity_np(pthread_self(), sizeof *saved, saved) != 0)
        return 0;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(core, &one);
    return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
}

/* The cores the serial side takes in turn. The two vCPUs of this kind of
 * VM do not run at one speed (the host runs one of them beside other work
 * for tens of seconds at a time), and an unpinned serial thread stays on
 * whichever core the kernel gave it: a run's speed-ups were then the two
 * cores' combined speed over the one core's that serial happened to sit
 * on, which differed from run to run (and gave 2.2x on 2 cores). Serial
 * sample k runs on core k mod n of the cores this process may use, so the
 * two serial samples around every mode are one on each core and their
 * geometric mean is the speed of one thread on an average core. */
typedef struct core_list {
    int core[CPU_SETSIZE < 64 ? CPU_SETSIZE : 64];
    int n;
} core_list;

static core_list allowed_cores(void)
{
    core_list l = {{0}, 0};
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) != 0)
        return l;
    for (int c = 0; c < CPU_SETSIZE && l.n < (int)(sizeof l.core / sizeof l.core[0]); c++)
        if (CPU_ISSET(c, &set))
            l.core[l.n++] = c;
    return l;
}

/* The timed steps in chunks of about CHUNK_S: us/step over the chunks in
 * which our threads never waited for a CPU (with no more threads than
 * CPUs), so that a sample shared with other processes still measures the
 * fleet while it held its cores (run on until `steps` such steps, or
 * BENCH_EXTEND times as many in all); disturbed when fewer than
 * BENCH_CLEAN_SHARE of the steps run were undisturbed. */
static sample measure_once(const dyn_vehicle *v, int count, const config *c, long steps, int cpus,
                           double sample_s, int core, int hurry)
{
    sample r = {0, 0, 0, 0, 0, -1, 0, 0};
    /* The serial side on a given core (see core_list): bound before the
     * fleet is made, so that its warm-up and timed steps run there. */
    cpu_set_t saved;
    const int bound = core >= 0 && pin_self(core, &saved);
    eng_fleet *f = fleet_make(v, count, c);
    if (!f) {
        if (bound)
            pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
        return r;
    }
    const eng_barrier_stats b0 = eng_fleet_barrier_stats(f);
    r.threads = eng_fleet_threads(f);
    const int own_cpus = r.threads <= cpus;
    long chunk = (long)((double)steps * CHUNK_S / sample_s);
    const int cpu0 = sched_getcpu();
    const bench_chunked t =
        bench_time_chunks_upto(bench_fleet_steps, f, steps, chunk < 1 ? 1 : chunk,
                               own_cpus ? BENCH_CHUNK_TOL : INFINITY, hurry ? 1 : BENCH_EXTEND);
    const int cpu1 = sched_getcpu();
    r.cpu = cpu0 == cpu1 ? cpu0 : -1;
    r.us_per_step = t.per_unit * 1e6;
    r.wait = t.wait;
    r.clean = t.units > 0 ? (double)t.clean_units / (double)t.units : 0;
    const eng_barrier_stats b1 = eng_fleet_barrier_stats(f);
    const double rounds = (double)(b1.rounds - b0.rounds);
    r.bar_us = rounds > 0 ? (b1.mean_wait_s * (double)b1.rounds -
                             b0.mean_wait_s * (double)b0.rounds) / rounds * 1e6
                          : 0;
    r.disturbed = own_cpus && r.clean < BENCH_CLEAN_SHARE;
    r.ok = 1;
    eng_fleet_destroy(f);
    if (bound)
        pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
    return r;
}

/* One sample through bench_measure: a disturbed one is measured again
 * (up to BENCH_RETRIES times) and the least disturbed kept. */
typedef struct measure_ctx {
    const dyn_vehicle *v;
    const config *c;
    int count, cpus, core, hurry;
    long steps;
    double sample_s;
    sample tried[BENCH_RETRIES + 1];
    int ntried;
} measure_ctx;

static bench_sample measure_cb(void *p)
{
    measure_ctx *m = p;
    const sample r =
        measure_once(m->v, m->count, m->c, m->steps, m->cpus, m->sample_s, m->core, m->hurry);
    if (m->ntried < BENCH_RETRIES + 1)
        m->tried[m->ntried++] = r;
    /* Of retries the one with the most undisturbed chunks is kept. */
    return (bench_sample){r.us_per_step, 1 - r.clean, r.disturbed, r.ok};
}

/* A fleet size's time budget: once its samples have taken BUDGET x their
 * nominal time (the machine is busy: chunks run on and samples are
 * measured again), the rest are timed once each, exactly their steps,
 * disturbed or not (their rounds are still left out when disturbed), so
 * that a run on a loaded machine ends in minutes and says it was loaded. */
#define BUDGET 2.5

/* hurry: this fleet size's budget is spent (counted in *hurried). */
static sample measure(const dyn_vehicle *v, int count, const config *c, long steps, int cpus,
                      double sample_s, int core, int hurry, int *hurried, bench_tally *t)
{
    if (steps <= 0)
        return (sample){0};
    if (hurry) {
        const sample r = measure_once(v, count, c, steps, cpus, sample_s, core, 1);
        t->samples++;
        (*hurried)++;
        t->disturbed += r.ok && r.disturbed;
        return r;
    }
    measure_ctx m = {v, c, count, cpus, core, 0, steps, sample_s, {{0}}, 0};
    const bench_sample kept = bench_measure(measure_cb, &m, t);
    /* The kept one's full record (barrier figures, threads). */
    for (int k = 0; k < m.ntried; k++)
        if (m.tried[k].ok && m.tried[k].us_per_step == kept.value)
            return m.tried[k];
    return (sample){0};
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

/* The median (and range) of every serial sample of the table. */
static bench_spread serial_spread(sample (*ser)[CONFIGS - 1], int rounds)
{
    static double us[(BENCH_MAX_ROUNDS + 1) * (CONFIGS - 1)];
    int n = 0;
    for (int r = 0; r <= rounds; r++)
        for (int k = 0; k < (r < rounds ? CONFIGS - 1 : 1); k++)
            if (ser[r][k].ok)
                us[n++] = ser[r][k].us_per_step;
    bench_spread s = {0, 0, 0, 0, n};
    if (n == 0)
        return s;
    s.median = bench_median(us, n); /* sorts */
    s.min = us[0];
    s.max = us[n - 1];
    s.pct = s.median != 0 ? 100 * (s.max - s.min) / 2 / s.median : 0;
    return s;
}

/* The serial side's speed on each core it ran on: the cores' medians and
 * the median over adjacent pairs (sample k on one core, k + 1 on the
 * other, a mode's sample between them) of the later core's time over the
 * earlier one's, oriented as core b over core a. This is the asymmetry of
 * the two vCPUs that the speed-ups would carry if serial ran on one. */
static void print_serial_cores(sample (*ser)[CONFIGS - 1], int rounds, int count)
{
    static sample seq[(BENCH_MAX_ROUNDS + 1) * (CONFIGS - 1)];
    int n = 0;
    for (int r = 0; r <= rounds; r++)
        for (int k = 0; k < (r < rounds ? CONFIGS - 1 : 1); k++)
            seq[n++] = ser[r][k];
    int ca = -1, cb = -1;
    static double on_a[sizeof seq / sizeof seq[0]], on_b[sizeof seq / sizeof seq[0]];
    static double pair[sizeof seq / sizeof seq[0]];
    int na = 0, nb = 0, np = 0, moved = 0;
    for (int i = 0; i < n; i++) {
        if (!seq[i].ok)
            continue;
        if (seq[i].cpu < 0) {
            moved++;
            continue;
        }
        if (ca < 0)
            ca = seq[i].cpu;
        else if (cb < 0 && seq[i].cpu != ca)
            cb = seq[i].cpu;
        if (seq[i].cpu == ca)
            on_a[na++] = seq[i].us_per_step;
        else if (seq[i].cpu == cb)
            on_b[nb++] = seq[i].us_per_step;
        if (i > 0 && seq[i - 1].ok && seq[i - 1].cpu >= 0 && seq[i].cpu >= 0 &&
            seq[i - 1].cpu != seq[i].cpu && !seq[i].disturbed && !seq[i - 1].disturbed)
            pair[np++] = seq[i].cpu == cb ? seq[i].us_per_step / seq[i - 1].us_per_step
                                          : seq[i - 1].us_per_step / seq[i].us_per_step;
    }
    printf("%8s serial by core: %d samples on core %d", "", na, ca);
    if (na)
        printf(" (median %.2f us)", bench_median(on_a, na));
    if (cb >= 0) {
        printf(", %d on core %d (median %.2f us)", nb, cb, bench_median(on_b, nb));
        if (np) {
            const bench_spread p = bench_spread_of(pair, np);
            printf("; core %d / core %d, adjacent pairs: %.3f (%.3f..%.3f, %d pairs)", cb, ca,
                   p.median, p.min, p.max, np);
        }
    }
    if (moved)
        printf(", %d migrated during the sample", moved);
    printf("\n");
    (void)count;
}

/* The fleet table for `count` vehicles. Each round runs serial before and
 * after every other configuration (S E S Ep S F S Fp, and the next round's
 * first S closes the last bracket): a mode's speed-up in a round is the
 * geometric mean of the two serial samples around it over its own time, so
 * that the machine's drift within a round cancels; the figure is the median
 * of the rounds' speed-ups with its spread. */
static void fleet_rows(const dyn_vehicle *v, int count, int fleet_workers, int cpus, int rounds,
                       double sample_s, const core_list *cores, FILE *csv)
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
    bench_tally tally = {0, 0, 0};
    /* Serial sample k (counted over the whole table) on core k mod n. */
    int nser = 0, hurried = 0;
    const double start = bench_now();
    const double budget = BUDGET * rounds * (2 * (CONFIGS - 1)) * (sample_s + WARM_S);
#define SERIAL_CORE() (cores->n > 1 ? cores->core[nser++ % cores->n] : -1)
#define HURRY() (bench_now() - start > budget)
    for (int r = 0; r < rounds; r++)
        for (int c = 1; c < CONFIGS; c++) {
            ser[r][c - 1] = measure(v, count, &cfg[0], steps[0], cpus, sample_s, SERIAL_CORE(),
                                    HURRY(), &hurried, &tally);
            smp[c][r] =
                measure(v, count, &cfg[c], steps[c], cpus, sample_s, -1, HURRY(), &hurried, &tally);
        }
    ser[rounds][0] = measure(v, count, &cfg[0], steps[0], cpus, sample_s, SERIAL_CORE(), HURRY(),
                             &hurried, &tally);
#undef SERIAL_CORE
#undef HURRY
    for (int c = 0; c < CONFIGS; c++) {
        double us[BENCH_MAX_ROUNDS * CONFIGS], bar[BENCH_MAX_ROUNDS * CONFIGS];
        double ratio[BENCH_MAX_ROUNDS], wait[BENCH_MAX_ROUNDS * CONFIGS];
        unsigned char bad[BENCH_MAX_ROUNDS];
        int n = 0, nr = 0;
        for (int r = 0; r < rounds; r++) {
            if (c == 0) {
                /* Every serial sample of the round (the ratio is 1). */
                for (int k = 0; k < CONFIGS - 1; k++)
                    if (ser[r][k].ok && n < BENCH_MAX_ROUNDS) {
                        us[n] = ser[r][k].us_per_step;
                        bar[n] = 0;
                        wait[n] = ser[r][k].wait;
                        n++;
                    }
                bad[nr] = 0;
                ratio[nr++] = 1;
                continue;
            }
            const sample *before = &ser[r][c - 1];
            const sample *after = c < CONFIGS - 1 ? &ser[r][c] : &ser[r + 1][0];
            if (!smp[c][r].ok || !before->ok || !after->ok)
                continue;
            us[n] = smp[c][r].us_per_step;
            bar[n] = smp[c][r].bar_us;
            wait[n] = smp[c][r].wait;
            n++;
            /* The round's ratio from its own adjacent samples (S M S). */
            bad[nr] = (unsigned char)(smp[c][r].disturbed || before->disturbed || after->disturbed);
            ratio[nr++] =
                bench_bracket(before->us_per_step, after->us_per_step) / smp[c][r].us_per_step;
        }
        if (n == 0 || nr == 0)
            continue;
        /* Every round's ratio, in order ('*': a side was disturbed), so that
         * a reader can tell a drift or two clusters from noise. */
        if (c > 0) {
            printf("# rounds engine/%d/%s%s", count, eng_mode_name(cfg[c].mode),
                   cfg[c].pin ? "/pinned" : "");
            for (int i = 0; i < nr; i++)
                printf(" %.3f%s", ratio[i], bad[i] ? "*" : "");
            printf("\n");
        }
        const bench_spread t = c == 0 ? serial_spread(ser, rounds) : bench_spread_of(us, n);
        const bench_spread b = bench_spread_of(bar, n);
        const bench_spread w = bench_spread_of(wait, n);
        const bench_ratio sp = bench_ratio_of(ratio, bad, nr);
        const int threads = c == 0 ? ser[0][0].threads : smp[c][0].threads;
        printf("%8d %-10s %4s %7d %12.2f %16.0f %12.2f %8.2fx %6.1f%% %5.2f..%-5.2f %5d/%-3d%s %5.3f\n",
               count, eng_mode_name(cfg[c].mode),
               c == 0 && cores->n > 1 ? "alt" : cfg[c].pin ? "yes" : "no", threads, t.median,
               count / (t.median * 1e-6), b.median, sp.s.median, sp.s.pct, sp.s.min, sp.s.max,
               sp.clean, sp.rounds, sp.all_used ? "!" : " ", w.median);
        if (csv)
            fprintf(csv, "fleet,%s,%d,%d,%d,%d,%.4f,%.0f,%.4f,%.4f,%.4f,%.4f,%d,%.3f,%d\n",
                    eng_mode_name(cfg[c].mode), count, cfg[c].workers, cfg[c].pin, threads,
                    t.median, count / (t.median * 1e-6), b.median, sp.s.median, sp.s.min,
                    sp.s.max, sp.rounds, w.median, sp.clean);
        if (c > 0) {
            char key[96];
            snprintf(key, sizeof key, "engine/%d/%s%s", count, eng_mode_name(cfg[c].mode),
                     cfg[c].pin ? "/pinned" : "");
            bench_ratio_line(stdout, key, &sp);
        }
    }
    print_serial_cores(ser, rounds, count);
    printf("%8s %d samples, %d measured again (run delay above %.2f core), %d kept disturbed\n",
           "", tally.samples, tally.retried, BENCH_WAIT_LIMIT, tally.disturbed);
    if (hurried)
        printf("%8s time budget (%.0f s, %.1f x nominal) spent: the last %d samples were "
               "timed once each, disturbed or not (a busy machine)\n",
               "", budget, BUDGET, hurried);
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
                     "wait_cores,clean_rounds\n");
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
    const double sample_s = o->quick ? QUICK_SAMPLE_S : SAMPLE_S;
    const int rounds = o->quick ? 5 : 15;
    const core_list cores = allowed_cores();
    printf("# %d rounds per fleet size, serial around every mode (S E S Ep S F S Fp, S): each "
           "sample a fresh fleet, %.0f ms of warm-up steps, then >= %d steps timed for about "
           "%.2f s; us/step and barrier us medians over the samples; speed-up: each round's "
           "(geometric mean of the serial samples just before and after) / mode, the median "
           "over the rounds whose three samples were undisturbed, spread half their range "
           "(least..most); clean: those rounds / all (! : fewer than %d clean, every round "
           "used: a loaded figure); wait: the median run delay of our threads (time runnable "
           "but waiting for a CPU) as a share of the sample, in cores; a sample with no more "
           "threads than CPUs and wait above %.2f was disturbed and is measured again, up to "
           "%d times, until the fleet size has taken %.1f x its nominal time (then once each)\n",
           rounds, WARM_S * 1e3, MIN_STEPS, sample_s, BENCH_MIN_CLEAN, BENCH_WAIT_LIMIT,
           BENCH_RETRIES, BUDGET);
    printf("# placement: with --pin the caller is core 0 and fleet worker k core k mod %d (one "
           "PU each, hwloc); an unpinned fleet's threads are the kernel's to place; the serial "
           "side runs on the cores in turn (serial sample k on core k mod %d of those allowed), "
           "so the two serial samples around a mode are one on each core and a speed-up is "
           "over one thread on an average core, not on whichever core serial sat on (the two "
           "vCPUs' speeds differ: see 'serial by core')\n",
           info.cores, cores.n > 1 ? cores.n : 1);
    printf("# rounds KEY: every round's speed-up in order (* a side disturbed)\n\n");
    printf("%8s %-10s %4s %7s %12s %16s %12s %9s %7s %12s %9s %5s\n", "vehicles", "mode", "pin",
           "threads", "us/step", "vehicle-steps/s", "barrier us", "speed-up", "spread",
           "least..most", "clean", "wait");
    for (int c = 0; c < ncounts; c++)
        fleet_rows(&v, counts[c], fleet_workers, (int)sysconf(_SC_NPROCESSORS_ONLN), rounds,
                   sample_s, &cores, csv);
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
