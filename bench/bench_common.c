/* SPDX-License-Identifier: MIT */
#include "bench.h"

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

void bench_probe_start(bench_probe *p)
{
    p->busy = busy_seconds();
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

void bench_print_footer(const bench_probe *run)
{
    char load[64];
    bench_load(load, sizeof load);
    printf("# load average at the end: %s; other processes used %.2f of a core over the run\n",
           load, bench_probe_others(run));
}
