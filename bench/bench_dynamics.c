/* SPDX-License-Identifier: MIT
 * auvsim bench dynamics: the cost of the equations of motion and the
 * accuracy of each integrator at the thesis's step sizes. */
#include "fio.h"
#include "bench.h"

#include "dyn.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* Keeps the optimiser from discarding the measured work. */
static volatile double sink;

static dyn_state turn_start(void)
{
    dyn_state s = dyn_state_zero();
    s.pos[2] = 20;
    s.nu[0] = 1.5;
    s.act[DYN_ACT_RPM] = 1193.662;
    return s;
}

/* The accuracy manoeuvre: a 60 s turn at full rudder with the stern planes
 * working, from trim at 1.5 m/s. */
static const dyn_command turn_cmd = {{-20 * DYN_DEG, 5 * DYN_DEG, 0, 0, 1193.662}};

/* CPU seconds of the calling thread: the work itself, without the time the
 * thread waited for a core (the machine is often shared). */
static double thread_cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct timing {
    double wall, cpu; /* seconds per call: wall over the undisturbed chunks, CPU over all */
    int disturbed;    /* fewer than half the calls in undisturbed chunks */
} timing;

/* What a chunk of calls runs: force evaluations (integ < 0) or steps. */
typedef struct calls {
    const dyn_vehicle *v;
    int integ;
    dyn_state s;
    dyn_env env;
    long i;
} calls;

static void run_calls(void *ctx, long n)
{
    calls *c = ctx;
    if (c->integ < 0) {
        dyn_forces f;
        for (long k = 0; k < n; k++, c->i++) {
            c->s.nu[2] = 1e-9 * (double)(c->i & 1023); /* defeat hoisting */
            dyn_forces_eval(c->v, &c->s, &f);
            sink += f.nu_dot[0];
        }
        return;
    }
    for (long k = 0; k < n; k++)
        dyn_step(c->v, &c->s, &turn_cmd, &c->env, 0.01, (dyn_integrator)c->integ, NULL, NULL,
                 NULL, NULL);
    sink += c->s.pos[0];
}

/* Calls per chunk: about 0.5-2 ms at 0.1-0.5 us a call. */
#define DYN_CHUNK 4000

/* n calls timed in chunks (bench_time_chunks): the wall time per call of
 * the chunks in which this thread did not wait for a core, and the thread's
 * CPU time per call over every chunk. */
static timing time_calls(const dyn_vehicle *v, int integ, long n)
{
    calls c = {v, integ, turn_start(), {.current = {0, 0, 0}}, 0};
    if (integ < 0) {
        c.s.nu[1] = 0.1;
        c.s.nu[5] = 0.05;
    }
    const double c0 = thread_cpu();
    const bench_chunked ch = bench_time_chunks(run_calls, &c, n, DYN_CHUNK, BENCH_CHUNK_TOL);
    const double cpu = thread_cpu() - c0;
    return (timing){ch.per_unit, ch.units > 0 ? cpu / (double)ch.units : 0,
                    bench_chunked_disturbed(&ch)};
}

static dyn_state fly_turn(const dyn_vehicle *v, dyn_integrator integ, double dt, double t_end)
{
    dyn_state s = turn_start();
    dyn_env env = {.current = {0, 0, 0}};
    long n = lround(t_end / dt);
    for (long i = 0; i < n; i++)
        dyn_step(v, &s, &turn_cmd, &env, dt, integ, NULL, NULL, NULL, NULL);
    return s;
}

int bench_dynamics(const bench_opts *o)
{
    static dyn_vehicle v;
    dyn_error err;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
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
        fprintf(csv, "table,integrator,dt,us_per_force_eval,us_per_step,steps_per_s,"
                     "real_time_factor,pos_error_m,cpu_us_per_step,spread_percent\n");
    }
    const int rounds = o->quick ? 5 : 7;
    const long nf = o->quick ? 200000 : 1000000, ns = o->quick ? 50000 : 500000;

    bench_print_header(o, "auvsim bench dynamics: one vehicle, one core");
    /* Rounds interleaved: each round times the force evaluation and every
     * integrator once (forces euler modified-euler rk4, again), so that the
     * machine's drift shows as spread instead of between the rows. */
    double fw[BENCH_MAX_ROUNDS], fc[BENCH_MAX_ROUNDS];
    double sw[DYN_INTEGRATOR_COUNT][BENCH_MAX_ROUNDS], sc[DYN_INTEGRATOR_COUNT][BENCH_MAX_ROUNDS];
    unsigned char fbad[BENCH_MAX_ROUNDS], sbad[DYN_INTEGRATOR_COUNT][BENCH_MAX_ROUNDS];
    int disturbed = 0;
    /* Warm-up, untimed: the first round would otherwise pay for the
     * caches, the branch predictors and the pages. */
    time_calls(&v, -1, nf / 10);
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++)
        time_calls(&v, i, ns / 10);
    for (int r = 0; r < rounds; r++) {
        timing t = time_calls(&v, -1, nf);
        fw[r] = t.wall;
        fc[r] = t.cpu;
        fbad[r] = (unsigned char)t.disturbed;
        disturbed += t.disturbed;
        for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
            t = time_calls(&v, i, ns);
            sw[i][r] = t.wall;
            sc[i][r] = t.cpu;
            sbad[i][r] = (unsigned char)t.disturbed;
            disturbed += t.disturbed;
        }
    }
    const bench_ratio f = bench_ratio_of(fw, fbad, rounds), fcpu = bench_ratio_of(fc, NULL, rounds);
    printf("# %d rounds interleaved (forces euler modified-euler rk4, again), each sample timed "
           "in chunks of %d calls with the chunks in which this thread waited for a core left "
           "out (bench_time_chunks); medians over the rounds (a round with a disturbed sample "
           "left out of the wall columns), spread half their range; CPU: the thread's own CPU "
           "time over every chunk (without the time it waited for a core)\n",
           rounds, DYN_CHUNK);
    printf("\nforce evaluation (six equations, six parts, %d stations): %.3f us (spread %.1f%%; "
           "CPU %.3f us, spread %.1f%%; %d rounds x %ld, %d clean)\n\n",
           v.station_count, f.s.median * 1e6, f.s.pct, fcpu.s.median * 1e6, fcpu.s.pct, rounds,
           nf, f.clean);
    const double us_force = f.s.median * 1e6;
    printf("%-15s %8s %12s %7s %14s %16s %12s %7s %14s %12s %7s\n", "integrator", "stages",
           "us/step", "spread", "steps/s", "RT factor@0.01s", "CPU us/step", "spread",
           "CPU steps/s", "x force", "clean");
    bench_ratio wr[DYN_INTEGRATOR_COUNT], cr[DYN_INTEGRATOR_COUNT], xr[DYN_INTEGRATOR_COUNT];
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
        /* A step's cost in force evaluations, from the adjacent samples of
         * each round (the machine's speed cancels). */
        double x[BENCH_MAX_ROUNDS];
        unsigned char xbad[BENCH_MAX_ROUNDS];
        for (int r = 0; r < rounds; r++) {
            x[r] = fw[r] > 0 ? sw[i][r] / fw[r] : 0;
            xbad[r] = fbad[r] | sbad[i][r];
        }
        wr[i] = bench_ratio_of(sw[i], sbad[i], rounds);
        cr[i] = bench_ratio_of(sc[i], NULL, rounds);
        xr[i] = bench_ratio_of(x, xbad, rounds);
        const double per = wr[i].s.median;
        printf("%-15s %8d %12.3f %6.1f%% %14.0f %16.0f %12.3f %6.1f%% %14.0f %11.2fx %3d/%d%s\n",
               dyn_integrator_name((dyn_integrator)i), dyn_integrator_stages((dyn_integrator)i),
               per * 1e6, wr[i].s.pct, 1.0 / per, 0.01 / per, cr[i].s.median * 1e6, cr[i].s.pct,
               1.0 / cr[i].s.median, xr[i].s.median, xr[i].clean, rounds,
               xr[i].all_used ? " !" : "");
        if (csv)
            fprintf(csv, "speed,%s,0.01,%.4f,%.4f,%.0f,%.0f,,%.4f,%.2f\n",
                    dyn_integrator_name((dyn_integrator)i), us_force, per * 1e6, 1 / per,
                    0.01 / per, cr[i].s.median * 1e6, wr[i].s.pct);
    }
    printf("# %d of %d samples disturbed (fewer than half their calls in undisturbed chunks); "
           "x force: the step's wall time over the force evaluation's in the same round\n",
           disturbed, rounds * (1 + DYN_INTEGRATOR_COUNT));
    /* For bench/repeat.sh: the CPU times (the figures the load hardly
     * moves) and the steps' cost in force evaluations. */
    bench_ratio fc_us = fcpu;
    fc_us.s.median *= 1e6, fc_us.s.min *= 1e6, fc_us.s.max *= 1e6;
    bench_figure_line(stdout, "dynamics/forces/cpu_us", &fc_us);
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
        char key[96];
        snprintf(key, sizeof key, "dynamics/%s/cpu_us", dyn_integrator_name((dyn_integrator)i));
        bench_ratio c = cr[i];
        c.s.median *= 1e6, c.s.min *= 1e6, c.s.max *= 1e6;
        bench_figure_line(stdout, key, &c);
        snprintf(key, sizeof key, "dynamics/%s/x_force", dyn_integrator_name((dyn_integrator)i));
        bench_ratio_line(stdout, key, &xr[i]);
    }

    const double t_end = o->quick ? 10 : 60;
    printf("\naccuracy: %.0f s turn (rudder -20 deg, stern 5 deg, 1.5 m/s), position error "
           "against rk4 at dt 0.001 s\n",
           t_end);
    dyn_state ref = fly_turn(&v, DYN_RK4, 0.001, t_end);
    static const double dts[] = {0.01, 0.05, 0.1, 0.125, 0.15};
    printf("%-15s", "integrator");
    for (size_t k = 0; k < sizeof dts / sizeof dts[0]; k++)
        printf(" %9s%-5g", "dt ", dts[k]);
    printf("\n");
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
        printf("%-15s", dyn_integrator_name((dyn_integrator)i));
        for (size_t k = 0; k < sizeof dts / sizeof dts[0]; k++) {
            dyn_state s = fly_turn(&v, (dyn_integrator)i, dts[k], t_end);
            double e = 0;
            for (int a = 0; a < 3; a++)
                e += (s.pos[a] - ref.pos[a]) * (s.pos[a] - ref.pos[a]);
            e = sqrt(e);
            printf(" %12.3g m", e);
            if (csv)
                fprintf(csv, "accuracy,%s,%g,,,,,%.6g,,\n", dyn_integrator_name((dyn_integrator)i),
                        dts[k], e);
        }
        printf("\n");
    }
    printf("(final distance from the start: %.1f m; final heading %.1f deg)\n",
           sqrt(ref.pos[0] * ref.pos[0] + ref.pos[1] * ref.pos[1]), dyn_heading(&ref) / DYN_DEG);
    if (csv && fio_commit(&csv_out) != 0) {
        perror(o->csv_path);
        return 1;
    }
    return 0;
}
