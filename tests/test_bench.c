/* SPDX-License-Identifier: MIT
 * Tests of the benchmarks' shared statistics (bench/bench_common.c, issue 15
 * item 3): the median and spread of per-round ratios, a round left out
 * where a side of it was disturbed (and every round used, flagged, where
 * too few are clean), the disturbed-sample rule, re-measurement keeping the
 * least disturbed sample, chunked timing's bookkeeping and the
 * "# ratio" line bench/repeat.sh reads. Synthetic inputs only: nothing here
 * depends on the wall clock. */
#include "harness.h"

#include "bench.h"

#include <math.h>
#include <string.h>

static int test_spread_of_rounds(void)
{
    const double v[5] = {1.9, 1.7, 2.1, 1.8, 2.0};
    const bench_spread s = bench_spread_of(v, 5);
    ENSURE_NEAR(s.median, 1.9, 1e-12);
    ENSURE_NEAR(s.min, 1.7, 1e-12);
    ENSURE_NEAR(s.max, 2.1, 1e-12);
    ENSURE_NEAR(s.pct, 100 * 0.4 / 2 / 1.9, 1e-9);
    ENSURE(s.n == 5);
    ENSURE_NEAR(v[0], 1.9, 0); /* not modified */
    const double even[4] = {4, 1, 3, 2};
    ENSURE_NEAR(bench_spread_of(even, 4).median, 2.5, 1e-12);
    ENSURE(bench_spread_of(v, 0).n == 0);
    return 0;
}

/* The figure is the median of the rounds' own ratios, not the ratio of
 * the sides' medians: a round in which the machine was twice as slow for
 * both sides gives the same ratio as the others. */
static int test_pair_ratio_not_ratio_of_medians(void)
{
    const double a[5] = {10, 10, 20, 20, 20}, b[5] = {5, 5, 10, 10, 10};
    double r[5];
    for (int i = 0; i < 5; i++)
        r[i] = a[i] / b[i];
    const bench_ratio x = bench_ratio_of(r, NULL, 5);
    ENSURE_NEAR(x.s.median, 2.0, 1e-12);
    ENSURE_NEAR(x.s.pct, 0.0, 1e-12);
    ENSURE(x.clean == 5 && x.rounds == 5 && !x.all_used);
    return 0;
}

static int test_disturbed_rounds_left_out(void)
{
    const double r[6] = {1.80, 0.90, 1.84, 1.78, 3.10, 1.82};
    const unsigned char bad[6] = {0, 1, 0, 0, 1, 0};
    const bench_ratio x = bench_ratio_of(r, bad, 6);
    ENSURE(x.rounds == 6 && x.clean == 4 && !x.all_used);
    ENSURE_NEAR(x.s.median, 0.5 * (1.80 + 1.82), 1e-12);
    ENSURE_NEAR(x.s.min, 1.78, 1e-12);
    ENSURE_NEAR(x.s.max, 1.84, 1e-12);
    /* Too few clean rounds: every round, and the figure says so. */
    const unsigned char most_bad[6] = {1, 1, 0, 1, 1, 0};
    const bench_ratio y = bench_ratio_of(r, most_bad, 6);
    ENSURE(y.clean == 2 && y.all_used);
    ENSURE_NEAR(y.s.min, 0.90, 1e-12);
    ENSURE_NEAR(y.s.max, 3.10, 1e-12);
    /* Fewer rounds than BENCH_MIN_CLEAN, all clean: not a loaded figure. */
    const bench_ratio z = bench_ratio_of(r, NULL, 2);
    ENSURE(z.clean == 2 && !z.all_used);
    return 0;
}

static int test_disturbed_rule(void)
{
    ENSURE(!bench_disturbed(0.0, 1, 2));
    ENSURE(!bench_disturbed(BENCH_WAIT_LIMIT, 2, 2));
    ENSURE(bench_disturbed(BENCH_WAIT_LIMIT * 1.5, 1, 2));
    ENSURE(bench_disturbed(0.5, 2, 2));
    /* More threads than CPUs: they wait for each other, never judged. */
    ENSURE(!bench_disturbed(3.0, 7, 2));
    return 0;
}

typedef struct scripted {
    const bench_sample *seq;
    int n, next;
} scripted;

static bench_sample next_sample(void *p)
{
    scripted *s = p;
    return s->seq[s->next < s->n ? s->next++ : s->n - 1];
}

static int test_measure_again_keeps_least_disturbed(void)
{
    const bench_sample seq[3] = {{10.0, 0.30, 1, 1}, {7.0, 0.05, 1, 1}, {9.0, 0.20, 1, 1}};
    scripted s = {seq, 3, 0};
    bench_tally t = {0, 0, 0};
    const bench_sample k = bench_measure(next_sample, &s, &t);
    ENSURE_NEAR(k.value, 7.0, 0);
    ENSURE(k.disturbed);
    ENSURE(t.samples == 1 + BENCH_RETRIES && t.retried == BENCH_RETRIES && t.disturbed == 1);
    /* An undisturbed first sample is kept as it is. */
    const bench_sample calm[2] = {{5.0, 0.0, 0, 1}, {1.0, 0.0, 0, 1}};
    scripted c = {calm, 2, 0};
    const bench_sample k2 = bench_measure(next_sample, &c, &t);
    ENSURE_NEAR(k2.value, 5.0, 0);
    ENSURE(t.samples == 2 + BENCH_RETRIES && t.retried == BENCH_RETRIES && t.disturbed == 1);
    /* A clean retry ends the retries. */
    const bench_sample once_bad[3] = {{8.0, 0.4, 1, 1}, {6.0, 0.0, 0, 1}, {1.0, 0.0, 0, 1}};
    scripted o = {once_bad, 3, 0};
    bench_tally t2 = {0, 0, 0};
    const bench_sample k3 = bench_measure(next_sample, &o, &t2);
    ENSURE_NEAR(k3.value, 6.0, 0);
    ENSURE(!k3.disturbed && t2.samples == 2 && t2.retried == 1 && t2.disturbed == 0);
    return 0;
}

static void count_units(void *p, long n) { *(long *)p += n; }

/* With an infinite tolerance (more threads than CPUs) every chunk counts:
 * exactly the units asked for, in ceil(units / chunk) chunks. */
static int test_chunks_bookkeeping(void)
{
    long done = 0;
    const bench_chunked c = bench_time_chunks(count_units, &done, 1000, 300, INFINITY);
    ENSURE(done == 1000 && c.units == 1000 && c.clean_units == 1000);
    ENSURE(c.chunks == 4 && c.clean == 4);
    ENSURE(c.per_unit >= 0 && c.wait >= 0);
    done = 0;
    const bench_chunked one = bench_time_chunks(count_units, &done, 5, 0, INFINITY);
    ENSURE(done == 5 && one.chunks == 5);
    return 0;
}

/* A tolerance below zero judges every chunk disturbed: the chunks run on
 * to BENCH_EXTEND x the units, or exactly `extend` x with the _upto form
 * (bench engine once a fleet size's time budget is spent). */
static int test_chunks_extend_limit(void)
{
    long done = 0;
    const bench_chunked all = bench_time_chunks(count_units, &done, 100, 10, -1);
    ENSURE(done == 100 * BENCH_EXTEND && all.units == done && all.clean_units == 0);
    ENSURE(all.clean == 0 && bench_chunked_disturbed(&all));
    done = 0;
    const bench_chunked once = bench_time_chunks_upto(count_units, &done, 100, 10, -1, 1);
    ENSURE(done == 100 && once.units == 100 && once.chunks == 10 && once.clean_units == 0);
    ENSURE(bench_chunked_disturbed(&once));
    done = 0;
    const bench_chunked two = bench_time_chunks_upto(count_units, &done, 100, 10, -1, 2);
    ENSURE(done == 200 && two.chunks == 20);
    return 0;
}

static int test_ratio_line_format(void)
{
    const double r[3] = {1.5, 1.6, 1.7};
    const unsigned char bad[3] = {0, 1, 1};
    const bench_ratio x = bench_ratio_of(r, bad, 3);
    char buf[256] = {0};
    FILE *f = fmemopen(buf, sizeof buf - 1, "w");
    ENSURE(f != NULL);
    bench_ratio_line(f, "engine/256/fleet pinned", &x);
    fclose(f);
    ENSURE(strcmp(buf, "# ratio engine/256/fleet_pinned 1.6000 6.2% 1.5000 1.7000 1/3 loaded\n") ==
           0);
    return 0;
}

const test_case test_bench_cases[] = {
    {"spread_of_rounds", test_spread_of_rounds},
    {"pair_ratio_not_ratio_of_medians", test_pair_ratio_not_ratio_of_medians},
    {"disturbed_rounds_left_out", test_disturbed_rounds_left_out},
    {"disturbed_rule", test_disturbed_rule},
    {"measure_again_keeps_least_disturbed", test_measure_again_keeps_least_disturbed},
    {"chunks_bookkeeping", test_chunks_bookkeeping},
    {"chunks_extend_limit", test_chunks_extend_limit},
    {"ratio_line_format", test_ratio_line_format},
    {NULL, NULL},
};
