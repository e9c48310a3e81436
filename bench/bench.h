/* SPDX-License-Identifier: MIT
 * bench.h: auvsim's benchmarks, the contract. Each benchmark prints a table
 * to stdout (headed by the command that made it, the date and the machine)
 * and optionally writes it as CSV. Timings are medians of repeats; nothing
 * here is used by tests to judge speed. */
#ifndef AUVSIM_BENCH_H
#define AUVSIM_BENCH_H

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

/* What else the machine ran during a sample: the CPU time all processes
 * used (/proc/stat: user, nice, system, irq, softirq, steal over every CPU)
 * minus this process's own, as a share of one core (the kernel counts it in
 * 10 ms ticks, so a 0.25 s sample reads it within about 0.1 core). A sample
 * during which others took more than BENCH_BUSY_LIMIT of a core was
 * disturbed (it shared
 * a core with them, or the host took it): benchmarks measure it again, up
 * to BENCH_RETRIES times, keep the least disturbed, and print the share. */
#define BENCH_BUSY_LIMIT 0.25
#define BENCH_RETRIES 2
typedef struct bench_probe {
    double wall, own_cpu, busy; /* s at the start */
} bench_probe;
void bench_probe_start(bench_probe *p);
/* Others' share of one core since bench_probe_start (0 where /proc/stat
 * cannot be read; resolution one clock tick, 10 ms, over the sample). */
double bench_probe_others(const bench_probe *p);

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
