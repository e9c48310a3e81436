/* SPDX-License-Identifier: MIT */
#include "bench.h"

#include "eng.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void cpu_model(char *buf, size_t size)
{
    snprintf(buf, size, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) == 0) {
            char *c = strchr(line, ':');
            if (c) {
                c++;
                while (*c == ' ')
                    c++;
                c[strcspn(c, "\n")] = '\0';
                snprintf(buf, size, "%s", c);
            }
            break;
        }
    }
    fclose(f);
}

void bench_print_header(const bench_opts *o, const char *title)
{
    char cpu[256], date[64];
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", &tm);
    cpu_model(cpu, sizeof cpu);
    char load[64];
    bench_load(load, sizeof load);
    printf("# %s\n# command: %s\n# date: %s; machine: %s, %ld cores; load average %s\n",
           title, o && o->command ? o->command : "?", date, cpu, sysconf(_SC_NPROCESSORS_ONLN),
           load);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double bench_median(double *v, int n)
{
    if (n <= 0)
        return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bench_spread bench_spread_of(const double *v, int n)
{
    bench_spread r = {0, 0, 0, 0, n};
    if (n <= 0)
        return r;
    double tmp[BENCH_MAX_ROUNDS];
    if (n > BENCH_MAX_ROUNDS)
        n = r.n = BENCH_MAX_ROUNDS;
    memcpy(tmp, v, sizeof *tmp * (size_t)n);
    r.median = bench_median(tmp, n);
    r.min = tmp[0];
    r.max = tmp[n - 1];
    r.pct = r.median != 0 ? 100 * (r.max - r.min) / 2 / fabs(r.median) : 0;
    return r;
}

void bench_load(char *buf, unsigned long size)
{
    snprintf(buf, size, "?");
    FILE *f = fopen("/proc/loadavg", "r");
    if (!f)
        return;
    double a, b, c;
    if (fscanf(f, "%lf %lf %lf", &a, &b, &c) == 3)
        snprintf(buf, size, "%.2f %.2f %.2f", a, b, c);
    fclose(f);
}

double bench_bracket(double before, double after)
{
    return before > 0 && after > 0 ? sqrt(before * after) : (before > 0 ? before : after);
}

/* Busy CPU seconds of all CPUs since boot, or -1. */
static double busy_seconds(void)
{
    FILE *f = fopen("/proc/stat", "r");
    if (!f)
        return -1;
    unsigned long long u = 0, n = 0, sy = 0, id = 0, io = 0, irq = 0, sirq = 0, st = 0;
    const int got = fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &u, &n, &sy, &id,
                           &io, &irq, &sirq, &st);
    fclose(f);
    if (got < 4)
        return -1;
    const long hz = sysconf(_SC_CLK_TCK);
    return (double)(u + n + sy + irq + sirq + st) / (double)(hz > 0 ? hz : 100);
}

static double own_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The run delay (s) of every thread of this process so far, or -1 where
 * the kernel has no schedstat (CONFIG_SCHED_INFO). */
static double wait_seconds(void)
{
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return -1;
    double sum = 0;
    int read_any = 0;
    const struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char path[300];
        snprintf(path, sizeof path, "/proc/self/task/%s/schedstat", e->d_name);
        FILE *f = fopen(path, "r");
        if (!f)
            continue; /* the thread ended meanwhile */
        unsigned long long run = 0, delay = 0;
        if (fscanf(f, "%llu %llu", &run, &delay) == 2) {
            sum += (double)delay * 1e-9;
            read_any = 1;
        }
        fclose(f);
    }
    closedir(d);
    return read_any ? sum : -1;
}

void bench_probe_start(bench_probe *p)
{
    p->busy = busy_seconds();
    p->wait = wait_seconds();
    p->own_cpu = own_cpu_seconds();
    p->wall = bench_now();
}

double bench_probe_others(const bench_probe *p)
{
    const double busy = busy_seconds(), wall = bench_now() - p->wall;
    if (p->busy < 0 || busy < 0 || !(wall > 0))
        return 0;
    const double others = (busy - p->busy) - (own_cpu_seconds() - p->own_cpu);
    return others > 0 ? others / wall : 0;
}

double bench_probe_wait(const bench_probe *p)
{
    const double wait = wait_seconds(), wall = bench_now() - p->wall;
    if (p->wait < 0 || wait < 0 || !(wall > 0))
        return 0;
    return wait > p->wait ? (wait - p->wait) / wall : 0;
}

bench_chunked bench_time_chunks(void (*run)(void *ctx, long n), void *ctx, long units, long chunk,
                                double tol)
{
    return bench_time_chunks_upto(run, ctx, units, chunk, tol, BENCH_EXTEND);
}

bench_chunked bench_time_chunks_upto(void (*run)(void *ctx, long n), void *ctx, long units,
                                     long chunk, double tol, int extend)
{
    bench_chunked r = {0, 0, 0, 0, 0, 0};
    if (chunk < 1)
        chunk = 1;
    double all_t = 0, clean_t = 0;
    long all_u = 0, clean_u = 0;
    const double w_start = wait_seconds(), t_start = bench_now();
    double w0 = w_start;
    /* Until `units` undisturbed units, or `extend` x units in all. */
    const long most = units * (extend > 1 ? extend : 1);
    for (long done = 0; clean_u < units && done < most;) {
        long n = units - clean_u < chunk ? units - clean_u : chunk;
        if (n > most - done)
            n = most - done;
        const double t0 = bench_now();
        run(ctx, n);
        const double dt = bench_now() - t0;
        const double w1 = wait_seconds();
        const int ok = w0 >= 0 && w1 >= 0 && w1 - w0 <= tol * dt;
        all_t += dt;
        all_u += n;
        if (ok) {
            clean_t += dt;
            clean_u += n;
            r.clean++;
        }
        r.chunks++;
        done += n;
        w0 = w1;
    }
    const double wall = bench_now() - t_start;
    r.per_unit = clean_u > 0 ? clean_t / (double)clean_u : all_u > 0 ? all_t / (double)all_u : 0;
    r.units = all_u;
    r.clean_units = clean_u;
    r.wait = w_start >= 0 && w0 >= 0 && wall > 0 && w0 > w_start ? (w0 - w_start) / wall : 0;
    return r;
}

void bench_fleet_steps(void *fleet, long n)
{
    for (long i = 0; i < n; i++)
        eng_fleet_step(fleet);
}

int bench_chunked_disturbed(const bench_chunked *c)
{
    return c->units <= 0 || (double)c->clean_units < BENCH_CLEAN_SHARE * (double)c->units;
}

int bench_disturbed(double wait, int threads, int cpus)
{
    return threads <= cpus && wait > BENCH_WAIT_LIMIT;
}

bench_sample bench_measure(bench_sample (*once)(void *ctx), void *ctx, bench_tally *t)
{
    bench_sample best = once(ctx);
    t->samples++;
    for (int k = 0; k < BENCH_RETRIES && best.ok && best.disturbed; k++) {
        const bench_sample again = once(ctx);
        t->samples++;
        t->retried++;
        if (again.ok && again.wait < best.wait)
            best = again;
    }
    if (best.ok && best.disturbed)
        t->disturbed++;
    return best;
}

bench_ratio bench_ratio_of(const double *ratio, const unsigned char *bad, int n)
{
    bench_ratio r = {{0, 0, 0, 0, 0}, n, 0, 0};
    if (n > BENCH_MAX_ROUNDS)
        n = r.rounds = BENCH_MAX_ROUNDS;
    double clean[BENCH_MAX_ROUNDS];
    for (int i = 0; i < n; i++)
        if (!bad || !bad[i])
            clean[r.clean++] = ratio[i];
    if (r.clean >= BENCH_MIN_CLEAN || r.clean == n) {
        r.s = bench_spread_of(clean, r.clean);
    } else {
        r.all_used = 1;
        r.s = bench_spread_of(ratio, n);
    }
    return r;
}

static void figure_line(FILE *out, const char *kind, const char *key, const bench_ratio *r)
{
    char k[200];
    snprintf(k, sizeof k, "%s", key);
    for (char *c = k; *c; c++)
        if (*c == ' ' || *c == '\t')
            *c = '_';
    fprintf(out, "# %s %s %.4f %.1f%% %.4f %.4f %d/%d%s\n", kind, k, r->s.median, r->s.pct,
            r->s.min, r->s.max, r->clean, r->rounds, r->all_used ? " loaded" : "");
}

void bench_ratio_line(FILE *out, const char *key, const bench_ratio *r)
{
    figure_line(out, "ratio", key, r);
}

void bench_figure_line(FILE *out, const char *key, const bench_ratio *r)
{
    figure_line(out, "figure", key, r);
}

void bench_print_footer(const bench_probe *run)
{
    char load[64];
    bench_load(load, sizeof load);
    printf("# load average at the end: %s; other processes used %.2f of a core over the run\n",
           load, bench_probe_others(run));
}
