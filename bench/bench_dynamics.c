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
    double wall, cpu; /* seconds per call */
} timing;

static timing time_forces(const dyn_vehicle *v, long n)
{
    dyn_state s = turn_start();
    s.nu[1] = 0.1;
    s.nu[5] = 0.05;
    dyn_forces f;
    double t0 = bench_now(), c0 = thread_cpu();
    for (long i = 0; i < n; i++) {
        s.nu[2] = 1e-9 * (double)(i & 1023); /* defeat hoisting */
        dyn_forces_eval(v, &s, &f);
        sink += f.nu_dot[0];
    }
    return (timing){(bench_now() - t0) / (double)n, (thread_cpu() - c0) / (double)n};
}

static timing time_steps(const dyn_vehicle *v, dyn_integrator integ, long n)
{
    dyn_state s = turn_start();
    dyn_env env = {.current = {0, 0, 0}};
    double t0 = bench_now(), c0 = thread_cpu();
    for (long i = 0; i < n; i++)
        dyn_step(v, &s, &turn_cmd, &env, 0.01, integ, NULL, NULL, NULL, NULL);
    timing t = {(bench_now() - t0) / (double)n, (thread_cpu() - c0) / (double)n};
    sink += s.pos[0];
    return t;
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
    const int rounds = o->quick ? 3 : 7;
    const long nf = o->quick ? 20000 : 1000000, ns = o->quick ? 5000 : 500000;

    bench_print_header(o, "auvsim bench dynamics: one vehicle, one core");
    /* Rounds interleaved: each round times the force evaluation and every
     * integrator once (forces euler modified-euler rk4, again), so that the
     * machine's drift shows as spread instead of between the rows. */
    double fw[BENCH_MAX_ROUNDS], fc[BENCH_MAX_ROUNDS];
    double sw[DYN_INTEGRATOR_COUNT][BENCH_MAX_ROUNDS], sc[DYN_INTEGRATOR_COUNT][BENCH_MAX_ROUNDS];
    for (int r = 0; r < rounds; r++) {
        timing t = time_forces(&v, nf);
        fw[r] = t.wall;
        fc[r] = t.cpu;
        for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
            t = time_steps(&v, (dyn_integrator)i, ns);
            sw[i][r] = t.wall;
            sc[i][r] = t.cpu;
        }
    }
    const bench_spread f = bench_spread_of(fw, rounds), fcpu = bench_spread_of(fc, rounds);
    printf("# %d rounds interleaved (forces euler modified-euler rk4, again); medians over the "
           "rounds, spread half their range; CPU: the thread's own CPU time (without the time "
           "it waited for a core)\n",
           rounds);
    printf("\nforce evaluation (six equations, six parts, %d stations): %.3f us (spread %.1f%%; "
           "CPU %.3f us; %d rounds x %ld)\n\n",
           v.station_count, f.median * 1e6, f.pct, fcpu.median * 1e6, rounds, nf);
    const double us_force = f.median * 1e6;
    printf("%-15s %8s %12s %7s %14s %16s %12s %14s\n", "integrator", "stages", "us/step", "spread",
           "steps/s", "RT factor@0.01s", "CPU us/step", "CPU steps/s");
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
        const bench_spread w = bench_spread_of(sw[i], rounds), c = bench_spread_of(sc[i], rounds);
        const double per = w.median;
        printf("%-15s %8d %12.3f %6.1f%% %14.0f %16.0f %12.3f %14.0f\n",
               dyn_integrator_name((dyn_integrator)i), dyn_integrator_stages((dyn_integrator)i),
               per * 1e6, w.pct, 1.0 / per, 0.01 / per, c.median * 1e6, 1.0 / c.median);
        if (csv)
            fprintf(csv, "speed,%s,0.01,%.4f,%.4f,%.0f,%.0f,,%.4f,%.2f\n",
                    dyn_integrator_name((dyn_integrator)i), us_force, per * 1e6, 1 / per,
                    0.01 / per, c.median * 1e6, w.pct);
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
