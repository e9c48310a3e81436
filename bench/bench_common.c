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
