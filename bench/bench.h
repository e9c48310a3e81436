/* SPDX-License-Identifier: MIT
 * bench.h: auvsim's benchmarks, the contract. Each benchmark prints a table
 * to stdout (headed by the command that made it, the date and the machine)
 * and optionally writes it as CSV. Timings are medians of repeats; nothing
 * here is used by tests to judge speed. */
#ifndef AUVSIM_BENCH_H
#define AUVSIM_BENCH_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bench_opts {
    int quick;              /* a small subset, for tests */
    const char *csv_path;   /* write the table as CSV here, or NULL */
    const char *vehicle;    /* vehicle file (dynamics, engine), or NULL for the default */
    const char *command;    /* the command line that made the table, for its header */
    const char *plot_path;  /* frames: the PNG plot (NULL: beside the CSV, or frames.png) */
    int width, height;      /* frames: the target size (0: 1280 x 720) */
} bench_opts;

/* Each returns 0, or 1 when its input could not be loaded (message on
 * stderr). */
int bench_dynamics(const bench_opts *o);
int bench_terrain(const bench_opts *o);
/* G9 (bench/bench_paging.c): window swaps during a flight across many cells
 * of a mosaic cut from the bay, the mesh carried across each swap by
 * ter_vtra_rebase and, in alternate rounds, by a full build; the summary
 * and the frame-time trace around the swaps (--csv: every frame). */
int bench_paging(const bench_opts *o);
/* One flight each way, the summary rows; bench_terrain's G9 line. Returns
 * the rebase flight's worst swap frame over its median frame, NAN on
 * failure. */
struct ter_grid;
double bench_g9(const struct ter_grid *bay, int quick);
int bench_engine(const bench_opts *o);
/* The cost of a step in each world (open, sea, pool, bay), interleaved. */
int bench_worlds(const bench_opts *o);
/* The autopilot's step responses and its cost per step (bench/bench_gnc.c). */
int bench_gnc(const bench_opts *o);
/* Navigation error in a 2-hour bay survey (dead reckoning, dvl, tan) and the
 * sensors' cost (bench/bench_nav.c). */
int bench_nav(const bench_opts *o);
/* The forward-looking sonar's cost per step, interleaved (bench/bench_sonar.c). */
int bench_sonar(const bench_opts *o);
/* The frame-rate table of the thesis's Fig 4.6 (bench/bench_frames.c):
 * returns 0, 1 when the world cannot be made or a file not written, 3 when
 * no GL context could be had (neither EGL surfaceless nor an SDL window). */
int bench_frames(const bench_opts *o);

/* Shared helpers: monotonic seconds, and a header line naming the command,
 * the date and the machine (CPU model, core count). */
double bench_now(void);
void bench_print_header(const bench_opts *o, const char *title);
/* Median of n doubles (the array is sorted in place). */
double bench_median(double *v, int n);

/* Figures that are ratios of two timings (a speed-up, a fraction of a
 * ceiling) are measured interleaved: round by round, each side once per
 * round (A B A B ...), one ratio per round; the figure is the median of
 * the rounds' ratios and its spread the half-range of those ratios about
 * the median, in per cent ((max - min) / 2 / median). */
#define BENCH_MAX_ROUNDS 32
typedef struct bench_spread {
    double median, min, max;
    double pct; /* (max - min) / 2 / median * 100 */
    int n;
} bench_spread;
/* Of n values (not modified). */
bench_spread bench_spread_of(const double *v, int n);
/* Bracketed ratios: where one side is measured several times per round
 * (the serial fleet between every mode: S M1 S M2 S ...), a sample of the
 * other side is compared with the geometric mean of the reference samples
 * just before and just after it, so that a drift of the machine's speed
 * within the round cancels to first order. */
double bench_bracket(double before, double after);

/* What else the machine ran during a sample. The direct measure is the run
 * delay: the time this process's threads were runnable but waiting for a
 * CPU (the kernel's /proc/self/task/TID/schedstat, in ns), summed over the
 * threads, as a share of the sample's wall time ("wait", in cores). A
 * sample of a configuration with no more threads than CPUs whose wait is
 * above BENCH_WAIT_LIMIT was disturbed (someone else held a core it needed)
 * and is measured again, up to BENCH_RETRIES times, the least disturbed
 * kept. Where a configuration has more threads than CPUs its own threads
 * wait for each other and the wait cannot tell interference apart: it is
 * printed, not used. The host's stalls are not seen by the guest (this
 * kind of VM reports no steal time) and stay in the spread.
 * `others` (/proc/stat busy ticks of all CPUs less this process's CPU
 * time, a share of one core) is kept for the table's footer over the whole
 * run: its 10 ms ticks make it meaningless over one short sample. */
#define BENCH_WAIT_LIMIT 0.02
#define BENCH_RETRIES 2
typedef struct bench_probe {
    double wall, own_cpu, busy, wait; /* s at the start */
} bench_probe;
void bench_probe_start(bench_probe *p);
/* Others' share of one core since bench_probe_start (0 where /proc/stat
 * cannot be read; resolution one clock tick, 10 ms, over the sample). */
double bench_probe_others(const bench_probe *p);
/* This process's threads' run delay since bench_probe_start as a share of
 * the wall time (0 where schedstat cannot be read; threads that ended
 * meanwhile are not counted). */
double bench_probe_wait(const bench_probe *p);
/* Whether a sample with run-delay share `wait`, taken with `threads`
 * threads on `cpus` CPUs, was disturbed (see above). */
int bench_disturbed(double wait, int threads, int cpus);

/* A sample timed in chunks of `chunk` units (steps): the run delay of this
 * process's threads is read around every chunk (outside its timing), and a
 * chunk during which they waited more than `tol` of its wall time was
 * disturbed. Chunks are run until `units` units were undisturbed, or
 * BENCH_EXTEND x units in all. per_unit is the wall time per unit over the
 * undisturbed chunks, or over all of them where none was (clean 0); wait
 * the run delay over the whole sample as a share of it, in cores. Pass
 * tol = INFINITY where the configuration has more threads than CPUs (its
 * own threads wait for each other: every chunk counts). */
#define BENCH_EXTEND 6
typedef struct bench_chunked {
    double per_unit, wait;
    int chunks, clean;
    long units, clean_units; /* run, and undisturbed */
} bench_chunked;
bench_chunked bench_time_chunks(void (*run)(void *ctx, long n), void *ctx, long units, long chunk,
                                double tol);
/* The same with the most units run `extend` x units instead of
 * BENCH_EXTEND (1: exactly `units`, disturbed chunks and all; `bench
 * engine` once a fleet size has spent its time budget on a busy machine). */
bench_chunked bench_time_chunks_upto(void (*run)(void *ctx, long n), void *ctx, long units,
                                     long chunk, double tol, int extend);
/* bench_time_chunks' `run` for an engine fleet (an eng_fleet *): n steps. */
void bench_fleet_steps(void *fleet, long n);
#define BENCH_FLEET_CHUNK 500 /* steps of one vehicle: about 1-3 ms */
/* Whether a chunked sample was disturbed (fewer than BENCH_CLEAN_SHARE of
 * its units undisturbed). */
int bench_chunked_disturbed(const bench_chunked *c);

/* The share of a sample's units that must be undisturbed for the sample to
 * be so (bench_sample.disturbed: clean_units / units), and a chunk's
 * tolerance (run delay over its wall time). */
#define BENCH_CLEAN_SHARE 0.5
#define BENCH_CHUNK_TOL 0.01

/* One timed sample: `value` (a time, or any cost), how disturbed it was
 * (`wait`: its run-delay share, or the share of its chunks that were
 * disturbed; lower is better), whether it was disturbed; ok 0 where it
 * could not be measured. */
typedef struct bench_sample {
    double value, wait;
    int disturbed, ok;
} bench_sample;
/* Counts over a table's samples, for its footnote. */
typedef struct bench_tally {
    int samples;  /* measured, the re-measurements included */
    int retried;  /* re-measurements */
    int disturbed; /* kept although still disturbed (all retries were) */
} bench_tally;
/* `once` measures one sample (it calls bench_probe_start and
 * bench_probe_wait around its timed part, and fills `disturbed` with
 * bench_disturbed); a disturbed sample is measured again up to
 * BENCH_RETRIES times and the least disturbed kept. */
bench_sample bench_measure(bench_sample (*once)(void *ctx), void *ctx, bench_tally *t);

/* A ratio figure from interleaved rounds: ratio[i] is round i's ratio of
 * its adjacent samples (A_i / B_i, or a bracketed one), bad[i] nonzero
 * where a side of round i was disturbed (bad may be NULL). The figure is
 * the median of the undisturbed rounds' ratios with their spread, or of
 * all rounds where fewer than BENCH_MIN_CLEAN are undisturbed
 * (all_used 1 then: the figure is a loaded one). */
#define BENCH_MIN_CLEAN 3
typedef struct bench_ratio {
    bench_spread s; /* over the rounds used */
    int rounds;     /* rounds given */
    int clean;      /* rounds with neither side disturbed */
    int all_used;   /* 1: too few clean rounds, every round used */
} bench_ratio;
bench_ratio bench_ratio_of(const double *ratio, const unsigned char *bad, int n);
/* The machine-readable line every ratio figure is also printed as, for
 * bench/repeat.sh: "# ratio KEY MEDIAN SPREAD% MIN MAX CLEAN/ROUNDS"
 * (KEY has no spaces: they are written as '_'). */
void bench_ratio_line(FILE *out, const char *key, const bench_ratio *r);
/* The same line for a figure that is not a ratio but is compared between
 * runs all the same (a CPU time per step, a build time against its target):
 * "# figure KEY MEDIAN SPREAD% MIN MAX CLEAN/ROUNDS [loaded]", r over the
 * rounds' values. bench/repeat.sh compares both kinds. */
void bench_figure_line(FILE *out, const char *key, const bench_ratio *r);

/* A table's last line: the load average at its end and the share of a
 * core other processes used over the whole run (from `run`, started with
 * the table). */
void bench_print_footer(const bench_probe *run);

/* "uptime"'s load averages (1, 5, 15 min), for the table header; "?"
 * where /proc/loadavg cannot be read. */
void bench_load(char *buf, unsigned long size);

#ifdef __cplusplus
}
#endif

#endif
