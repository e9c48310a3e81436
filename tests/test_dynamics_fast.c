/* SPDX-License-Identifier: MIT
 * The precomputed and vectorised evaluation (issue 15, "Faster dynamics"):
 * the cross-flow integral laid out in lanes agrees with the trapezoid rule
 * written out as vehicle-model.md states it, on hulls whose station count
 * is odd (a padded lane) and whose spacing is uneven; and every on-line
 * edit re-derives what the evaluation precomputes. */
#include "harness.h"

#include "dyn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int load_default(dyn_vehicle *v)
{
    dyn_error err;
    if (dyn_vehicle_load_or_default(NULL, v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    return 0;
}

/* vehicle-model.md: Y = -(rho/2) Int D a/U dx, Z = -(rho/2) Int D b/U dx,
 * M = (rho/2) Int x D b/U dx, N = -(rho/2) Int x D a/U dx, trapezoid rule,
 * integrand 0 where U = 0. */
static void cross_flow_textbook(const dyn_vehicle *v, const double nu[6], double out[4])
{
    double f[DYN_MAX_STATIONS][4];
    for (int i = 0; i < v->station_count; i++) {
        const double x = v->station_x[i];
        const double a = nu[1] + x * nu[5], b = nu[2] - x * nu[4];
        const double U = sqrt(a * a + b * b);
        const double D = v->p[DYN_P_Cdy] * v->station_h[i] * a * a +
                         v->p[DYN_P_Cdz] * v->station_b[i] * b * b;
        f[i][0] = U > 0 ? D * a / U : 0;
        f[i][1] = U > 0 ? D * b / U : 0;
        f[i][2] = x * f[i][1];
        f[i][3] = x * f[i][0];
    }
    double s[4] = {0, 0, 0, 0};
    for (int i = 1; i < v->station_count; i++)
        for (int c = 0; c < 4; c++)
            s[c] += (v->station_x[i] - v->station_x[i - 1]) * (f[i][c] + f[i - 1][c]) / 2;
    const double hr = v->p[DYN_P_rho] / 2;
    out[0] = -hr * s[0];
    out[1] = -hr * s[1];
    out[2] = hr * s[2];
    out[3] = -hr * s[3];
}

static int test_cross_flow_lanes_match_the_trapezoid_rule(void)
{
    static dyn_vehicle v;
    ENSURE(load_default(&v) == 0);
    /* 7 stations, unevenly spaced and shaped: one lane runs padded. */
    static const double xs[7] = {-2.6, -2.1, -1.0, -0.2, 0.5, 1.7, 2.55};
    v.station_count = 7;
    for (int i = 0; i < 7; i++) {
        v.station_x[i] = xs[i];
        v.station_h[i] = 0.2 + 0.05 * i;
        v.station_b[i] = 0.6 - 0.04 * i;
    }
    dyn_error err;
    ENSURE(dyn_vehicle_derive(&v, &err) == 0);
    ENSURE(v.cf_count % DYN_CF_LANES == 0 && v.cf_count >= v.station_count);
    srand(15);
    for (int trial = 0; trial < 200; trial++) {
        dyn_state s = dyn_state_zero();
        for (int i = 0; i < 6; i++)
            s.nu[i] = 2.0 * rand() / RAND_MAX - 1;
        if (trial == 0)
            memset(s.nu, 0, sizeof s.nu); /* U = 0 at every station */
        if (trial == 1)
            s.nu[1] = s.nu[2] = 0;        /* U = 0 where x = 0 lies between stations */
        dyn_kin k;
        dyn_kin_prepare(&v, &s, NULL, &k);
        double ref[4];
        cross_flow_textbook(&v, s.nu, ref);
        double scale = 1e-9;
        for (int c = 0; c < 4; c++)
            scale = fmax(scale, fabs(ref[c]));
        for (int c = 0; c < 4; c++) {
            ENSURE(isfinite(k.cross_flow[c]));
            ENSURE_NEAR(k.cross_flow[c], ref[c], 1e-13 * scale);
        }
        if (trial == 0)
            for (int c = 0; c < 4; c++)
                ENSURE(k.cross_flow[c] == 0);
    }
    return 0;
}

/* An edit through dyn_vehicle_set gives exactly the forces of a vehicle
 * derived afresh from the edited parameters, and they differ from the
 * unedited ones: nothing the evaluation precomputes is left stale. */
static int test_edits_rederive_what_the_evaluation_precomputes(void)
{
    static dyn_vehicle base, edited, fresh;
    ENSURE(load_default(&base) == 0);
    static const struct {
        const char *name;
        double factor;
    } edits[] = {{"Cdy", 1.5}, {"Cdz", 0.5}, {"rho", 1.02}, {"W", 1.01},
                 {"B", 0.99},  {"xB", 0.5},  {"T_FIN", 2},  {"T_RPM", 0.5}};
    dyn_state s = dyn_state_zero();
    const double nu[6] = {1.4, 0.2, -0.15, 0.05, -0.08, 0.12};
    memcpy(s.nu, nu, sizeof nu);
    s.quat[0] = 0.98;
    s.quat[1] = 0.1;
    s.quat[2] = -0.15;
    s.quat[3] = 0.05;
    const dyn_command cmd = {{0.2, -0.1, 0.05, 0.05, 1000}};
    const dyn_env env = {.current = {0, 0, 0}};
    dyn_deriv d0;
    dyn_derivative(&base, &s, &cmd, &env, &d0, NULL, NULL, NULL);
    for (size_t e = 0; e < sizeof edits / sizeof edits[0]; e++) {
        edited = base;
        dyn_error err;
        const double old = edited.p[dyn_param_find(edits[e].name)];
        const double value = old != 0 ? old * edits[e].factor : 0.01;
        ENSURE(dyn_vehicle_set(&edited, edits[e].name, value, &err) == 0);
        fresh = base;
        memcpy(fresh.p, edited.p, sizeof fresh.p);
        ENSURE(dyn_vehicle_derive(&fresh, &err) == 0);
        dyn_deriv de, df;
        dyn_derivative(&edited, &s, &cmd, &env, &de, NULL, NULL, NULL);
        dyn_derivative(&fresh, &s, &cmd, &env, &df, NULL, NULL, NULL);
        ENSURE(memcmp(&de, &df, sizeof de) == 0);
        if (memcmp(&de, &d0, sizeof de) == 0) {
            fprintf(stderr, "editing %s changed nothing\n", edits[e].name);
            return 1;
        }
    }
    return 0;
}

const test_case test_dynamics_fast_cases[] = {
    {"cross_flow_lanes_match_the_trapezoid_rule", test_cross_flow_lanes_match_the_trapezoid_rule},
    {"edits_rederive_what_the_evaluation_precomputes",
     test_edits_rederive_what_the_evaluation_precomputes},
    {NULL, NULL},
};
