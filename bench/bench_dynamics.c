/* SPDX-License-Identifier: MIT
 * auvsim bench dynamics: the cost of the equations of motion and the
 * accuracy of each integrator at the thesis's step sizes. */
#include "fio.h"
#include "bench.h"

#include "dyn.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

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

static double time_forces(const dyn_vehicle *v, long n)
{
    dyn_state s = turn_start();
    s.nu[1] = 0.1;
    s.nu[5] = 0.05;
    dyn_forces f;
    double t0 = bench_now();
    for (long i = 0; i < n; i++) {
        s.nu[2] = 1e-9 * (double)(i & 1023); /* defeat hoisting */
        dyn_forces_eval(v, &s, &f);
        sink += f.nu_dot[0];
    }
    return (bench_now() - t0) / (double)n;
}

static double time_steps(const dyn_vehicle *v, dyn_integrator integ, long n)
{
    dyn_state s = turn_start();
    dyn_env env = {.current = {0, 0, 0}};
    double t0 = bench_now();
    for (long i = 0; i < n; i++)
        dyn_step(v, &s, &turn_cmd, &env, 0.01, integ, NULL, NULL, NULL, NULL);
    double dt = (bench_now() - t0) / (double)n;
    sink += s.pos[0];
    return dt;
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
                     "real_time_factor,pos_error_m\n");
    }
    const int repeats = o->quick ? 3 : 7;
    const long nf = o->quick ? 20000 : 2000000, ns = o->quick ? 5000 : 1000000;

    bench_print_header(o, "auvsim bench dynamics: one vehicle, one core");
    double tf[16];
    for (int r = 0; r < repeats; r++)
        tf[r] = time_forces(&v, nf);
    double us_force = bench_median(tf, repeats) * 1e6;
    printf("\nforce evaluation (six equations, six parts, %d stations): %.3f us (median of %d x "
           "%ld)\n\n",
           v.station_count, us_force, repeats, nf);
    printf("%-15s %8s %12s %14s %16s\n", "integrator", "stages", "us/step", "steps/s",
           "RT factor@0.01s");
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++) {
        double ts[16];
        for (int r = 0; r < repeats; r++)
            ts[r] = time_steps(&v, (dyn_integrator)i, ns);
        double per = bench_median(ts, repeats);
        printf("%-15s %8d %12.3f %14.0f %16.0f\n", dyn_integrator_name((dyn_integrator)i),
               dyn_integrator_stages((dyn_integrator)i), per * 1e6, 1.0 / per, 0.01 / per);
        if (csv)
            fprintf(csv, "speed,%s,0.01,%.4f,%.4f,%.0f,%.0f,\n",
                    dyn_integrator_name((dyn_integrator)i), us_force, per * 1e6, 1 / per,
                    0.01 / per);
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
                fprintf(csv, "accuracy,%s,%g,,,,,%.6g\n", dyn_integrator_name((dyn_integrator)i),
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
