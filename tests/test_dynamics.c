/* SPDX-License-Identifier: MIT
 * Tests of the equations of motion, the mass matrix and the integrators.
 * Each states the physical expectation it checks. */
#include "harness.h"
#include "harness_sim.h"

#include "dyn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* vehicle-model.md prints the mass matrix to three decimals. */
static int test_mass_matrix_matches_reference(void)
{
    static const double ref[6][6] = {
        {6023.301, 0, 0, 0, 332.049, 0},
        {0, 9639.896, 0, -380.575, 0, -485.265},
        {0, 0, 23755.296, 0, 2749.833, 0},
        {0, -380.575, 0, 4181.252, 13.58, 86.451},
        {332.049, 0, 2749.833, 13.58, 50022.282, 13.58},
        {0, -485.265, 0, 86.451, 13.58, 20874.057}};
    const dyn_vehicle *v = test_vehicle();
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j < 6; j++) {
            ENSURE_NEAR(v->mass_matrix[i][j], ref[i][j], 6e-4);
            ENSURE(v->mass_matrix[i][j] == v->mass_matrix[j][i]);
        }
    }
    ENSURE_NEAR(v->mass, 5443.425, 1e-3);
    return 0;
}

static int test_mass_inverse_times_matrix_is_identity(void)
{
    const dyn_vehicle *v = test_vehicle();
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j < 6; j++) {
            double s = 0;
            for (int k = 0; k < 6; k++)
                s += v->mass_inverse[i][k] * v->mass_matrix[k][j];
            ENSURE_NEAR(s, i == j ? 1.0 : 0.0, 1e-12);
        }
    }
    return 0;
}

static int test_invert_refuses_singular(void)
{
    double a[9] = {1, 2, 3, 2, 4, 6, 1, 0, 1}; /* row 2 = 2 row 1 */
    double inv[9];
    ENSURE(dyn_mat_invert(3, a, inv) == -1);
    /* A matrix needing a row swap (zero leading pivot) inverts fine. */
    double b[9] = {0, 1, 0, 1, 0, 0, 0, 0, 2};
    ENSURE(dyn_mat_invert(3, b, inv) == 0);
    ENSURE_NEAR(inv[1], 1, 0);
    ENSURE_NEAR(inv[8], 0.5, 0);
    return 0;
}

static int test_singular_mass_matrix_is_an_error(void)
{
    dyn_vehicle v = *test_vehicle();
    dyn_error err;
    /* -r3 Xudot = -m makes M[0][0] = 0 and row 1 degenerate. */
    double bad = v.mass / v.r3;
    ENSURE(dyn_vehicle_set(&v, "Xudot", bad, &err) == -1);
    ENSURE(strstr(err.msg, "mass matrix") != NULL);
    ENSURE(v.p[DYN_P_Xudot] == test_vehicle()->p[DYN_P_Xudot]); /* unchanged */
    ENSURE(dyn_vehicle_set(&v, "Xpq", 1.0, &err) == -1);
    ENSURE(strstr(err.msg, "did you mean") != NULL);
    /* A legal edit re-inverts the mass matrix. */
    ENSURE(dyn_vehicle_set(&v, "Xudot", -0.01, &err) == 0);
    ENSURE_NEAR(v.mass_matrix[0][0], v.mass + v.r3 * 0.01, 1e-9);
    ENSURE_NEAR(v.mass_inverse[0][0] * v.mass_matrix[0][0] + v.mass_inverse[0][4] * v.mass_matrix[4][0],
                1.0, 1e-12);
    return 0;
}

static dyn_state trim_state(double u, double rpm)
{
    dyn_state s = dyn_state_zero();
    s.pos[2] = 10;
    s.nu[0] = u;
    s.act[DYN_ACT_RPM] = rpm;
    return s;
}

static void run(const dyn_vehicle *v, dyn_state *s, const dyn_command *c, double dt, double t_end,
                dyn_integrator integ)
{
    dyn_env env = {.current = {0, 0, 0}};
    long n = lround(t_end / dt);
    for (long i = 0; i < n; i++)
        dyn_step(v, s, c, &env, dt, integ, NULL, NULL, NULL, NULL);
}

/* At trim (eta = 1) every term but r2 u^2 Xprop vanishes and Xprop = 0. */
static int test_straight_run_at_trim_holds_speed(void)
{
    dyn_vehicle v = *test_vehicle();
    dyn_error err;
    ENSURE(dyn_vehicle_set(&v, "RPM_MAX", 2500, &err) == 0);
    const double rpm = 60.0 / (2 * DYN_PI) * 2.5 / 0.012; /* 1989.4368 */
    ENSURE_NEAR(rpm, 1989.4368, 1e-4);
    dyn_state s = trim_state(2.5, rpm);
    dyn_command c = {{0, 0, 0, 0, rpm}};
    run(&v, &s, &c, 0.01, 60, DYN_RK4);
    ENSURE_NEAR(s.nu[0], 2.5, 1e-12);
    ENSURE_NEAR(s.pos[0], 150.0, 1e-9);
    ENSURE_NEAR(s.pos[1], 0, 1e-12);
    ENSURE_NEAR(s.pos[2], 10, 1e-12);
    for (int i = 1; i < 6; i++)
        ENSURE_NEAR(s.nu[i], 0, 1e-14);
    /* With the published 1500 rpm limit the same command saturates and the
     * vehicle slows towards 1500 / 795.7747 = 1.885 m/s. */
    dyn_state s2 = trim_state(2.5, rpm);
    run(test_vehicle(), &s2, &c, 0.01, 600, DYN_RK4);
    ENSURE_NEAR(s2.nu[0], 1500 / (60.0 / (2 * DYN_PI) / 0.012), 2e-3);
    return 0;
}

/* Torque-free rigid body: all hydrodynamics off and the hydrostatic moment
 * removed (CB at the CG, W = B). Energy 1/2 nu^T M_RB nu and the world-frame
 * linear and angular momenta must be conserved; this checks every
 * Newton-Euler term including the CG offset and products of inertia. */
static int test_torque_free_body_conserves_energy_and_momentum(void)
{
    dyn_vehicle v = *test_vehicle();
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        if (dyn_param_kind_of((dyn_param_id)i) == DYN_PK_COEF)
            v.p[i] = 0;
    v.p[DYN_P_Cdy] = v.p[DYN_P_Cdz] = v.p[DYN_P_Cd0] = 0;
    v.p[DYN_P_xG] = 0.12;
    v.p[DYN_P_yG] = -0.05;
    v.p[DYN_P_zG] = 0.061;
    v.p[DYN_P_xB] = v.p[DYN_P_xG];
    v.p[DYN_P_yB] = v.p[DYN_P_yG];
    v.p[DYN_P_zB] = v.p[DYN_P_zG];
    v.p[DYN_P_Ixy] = -40;
    v.p[DYN_P_Iyz] = 25;
    v.p[DYN_P_Ixz] = -60;
    dyn_error err;
    ENSURE(dyn_vehicle_derive(&v, &err) == 0);
    dyn_state s = dyn_state_zero();
    const double nu0[6] = {1.2, -0.4, 0.3, 0.8, -0.35, 0.5};
    memcpy(s.nu, nu0, sizeof nu0);
    dyn_command c = {{0, 0, 0, 0, 0}};
    const double m = v.mass;
    const double rG[3] = {v.p[DYN_P_xG], v.p[DYN_P_yG], v.p[DYN_P_zG]};

    double E0 = 0, P0[3] = {0}, H0[3] = {0};
    for (int step = 0; step <= 20000; step++) {
        if (step % 20000 == 0) {
            double M[6][6], R[3][3];
            dyn_rigid_body_matrix(&v, M);
            dyn_state_rotation(&s, R);
            double E = dyn_kinetic_energy(&M[0][0], s.nu);
            /* Body momenta: p = m (v + w x rG), h = I0 w + m rG x v. */
            const double *vel = s.nu, *w = s.nu + 3;
            double pb[3] = {m * (vel[0] + w[1] * rG[2] - w[2] * rG[1]),
                            m * (vel[1] + w[2] * rG[0] - w[0] * rG[2]),
                            m * (vel[2] + w[0] * rG[1] - w[1] * rG[0])};
            double hb[3];
            for (int i = 0; i < 3; i++)
                hb[i] = M[3 + i][3] * w[0] + M[3 + i][4] * w[1] + M[3 + i][5] * w[2];
            hb[0] += m * (rG[1] * vel[2] - rG[2] * vel[1]);
            hb[1] += m * (rG[2] * vel[0] - rG[0] * vel[2]);
            hb[2] += m * (rG[0] * vel[1] - rG[1] * vel[0]);
            double P[3], H[3];
            for (int i = 0; i < 3; i++) {
                P[i] = R[i][0] * pb[0] + R[i][1] * pb[1] + R[i][2] * pb[2];
                H[i] = R[i][0] * hb[0] + R[i][1] * hb[1] + R[i][2] * hb[2];
            }
            /* Angular momentum about the world origin: H + pos x P. */
            const double *o = s.pos;
            H[0] += o[1] * P[2] - o[2] * P[1];
            H[1] += o[2] * P[0] - o[0] * P[2];
            H[2] += o[0] * P[1] - o[1] * P[0];
            if (step == 0) {
                E0 = E;
                memcpy(P0, P, sizeof P);
                memcpy(H0, H, sizeof H);
            } else {
                ENSURE_NEAR(E, E0, 1e-9 * E0);
                for (int i = 0; i < 3; i++) {
                    ENSURE_NEAR(P[i], P0[i], 1e-8 * m);
                    ENSURE_NEAR(H[i], H0[i], 1e-7 * (fabs(H0[i]) + 1e4));
                }
            }
        }
        dyn_env env = {.current = {0, 0, 0}};
        ENSURE(dyn_step(&v, &s, &c, &env, 0.001, DYN_RK4, NULL, NULL, NULL, &err) == DYN_OK);
    }
    return 0;
}

/* A manoeuvre with every actuator moving, for the convergence tests. */
static dyn_state manoeuvre(dyn_integrator integ, double dt)
{
    dyn_state s = trim_state(1.5, 1193.66);
    dyn_command c = {{15 * DYN_DEG, 10 * DYN_DEG, -5 * DYN_DEG, 3 * DYN_DEG, 1400}};
    run(test_vehicle(), &s, &c, dt, 12.0, integ);
    return s;
}

static double pos_error(const dyn_state *a, const dyn_state *b)
{
    double e = 0;
    for (int i = 0; i < 3; i++)
        e += (a->pos[i] - b->pos[i]) * (a->pos[i] - b->pos[i]);
    return sqrt(e);
}

static int test_rk4_converges_at_fourth_order(void)
{
    dyn_state ref = manoeuvre(DYN_RK4, 0.0005);
    dyn_state a = manoeuvre(DYN_RK4, 0.04);
    dyn_state b = manoeuvre(DYN_RK4, 0.02);
    double ea = pos_error(&a, &ref), eb = pos_error(&b, &ref);
    double ratio = ea / eb;
    printf("    rk4 position error: dt 0.04 %.3g m, dt 0.02 %.3g m, ratio %.2f\n", ea, eb, ratio);
    ENSURE(ratio > 12 && ratio < 20); /* 16 in the limit */
    return 0;
}

static int test_euler_converges_at_first_order(void)
{
    dyn_state ref = manoeuvre(DYN_RK4, 0.001);
    for (int integ = DYN_EULER; integ <= DYN_MODIFIED_EULER; integ++) {
        dyn_state a = manoeuvre((dyn_integrator)integ, 0.01);
        dyn_state b = manoeuvre((dyn_integrator)integ, 0.005);
        double ea = pos_error(&a, &ref), eb = pos_error(&b, &ref);
        printf("    %s position error: dt 0.01 %.3g m, dt 0.005 %.3g m, ratio %.2f\n",
               dyn_integrator_name((dyn_integrator)integ), ea, eb, ea / eb);
        ENSURE(ea / eb > 1.7 && ea / eb < 2.3);
    }
    return 0;
}

static int test_attitude_extraction_round_trips(void)
{
    for (int i = -12; i <= 12; i++) {
        for (int j = -6; j <= 6; j++) {
            for (int k = -12; k <= 12; k++) {
                double phi = i * 15 * DYN_DEG, th = j * 15 * DYN_DEG, psi = k * 15 * DYN_DEG;
                if (i == -12)
                    phi = DYN_PI; /* (-pi, pi]: -180 is reported as +180 */
                if (k == -12)
                    psi = DYN_PI;
                dyn_state s = dyn_state_zero();
                dyn_state_set_euler(&s, phi, th, psi);
                double a, b, c;
                dyn_state_euler(&s, &a, &b, &c);
                if (j == 6 || j == -6) {
                    /* Nose vertical: only psi -+ phi is defined; roll reads 0. */
                    double comb = j == 6 ? psi - phi : psi + phi;
                    ENSURE_NEAR(a, 0, 0);
                    ENSURE_NEAR(b, th, 1e-7);
                    ENSURE_NEAR(dyn_angle_unwrap(comb, c), comb, 1e-7);
                } else {
                    /* +-180 deg may come back as either sign. */
                    ENSURE_NEAR(dyn_angle_unwrap(phi, a), phi, 1e-9);
                    ENSURE_NEAR(b, th, 1e-9);
                    ENSURE_NEAR(dyn_angle_unwrap(psi, c), psi, 1e-9);
                    ENSURE(a > -DYN_PI - 1e-15 && a <= DYN_PI && c > -DYN_PI - 1e-15 && c <= DYN_PI);
                }
                double hd = dyn_heading(&s);
                ENSURE(hd >= 0 && hd < 2 * DYN_PI);
                /* The H-matrix maps body points like R p + pos. */
                s.pos[0] = 3;
                s.pos[1] = -2;
                s.pos[2] = 7;
                double H[16], R[3][3], pb[3] = {1.5, -0.5, 0.25};
                dyn_state_hmatrix(&s, H);
                dyn_state_rotation(&s, R);
                for (int r = 0; r < 3; r++) {
                    double hw = H[r] * pb[0] + H[4 + r] * pb[1] + H[8 + r] * pb[2] + H[12 + r];
                    double rw = R[r][0] * pb[0] + R[r][1] * pb[1] + R[r][2] * pb[2] + s.pos[r];
                    ENSURE_NEAR(hw, rw, 1e-12);
                }
            }
        }
    }
    return 0;
}

static int test_force_signs(void)
{
    const dyn_vehicle *v = test_vehicle();
    dyn_forces f;
    dyn_state s = dyn_state_zero();
    /* Cross-flow drag opposes sway, heave, pitch and yaw motion. */
    s.nu[1] = 0.5;
    dyn_forces_eval(v, &s, &f);
    ENSURE(f.part[DYN_SWAY][DYN_PART_CROSS_FLOW] < 0);
    s = dyn_state_zero();
    s.nu[2] = 0.5;
    dyn_forces_eval(v, &s, &f);
    ENSURE(f.part[DYN_HEAVE][DYN_PART_CROSS_FLOW] < 0);
    s = dyn_state_zero();
    s.nu[4] = 0.2;
    dyn_forces_eval(v, &s, &f);
    ENSURE(f.part[DYN_PITCH][DYN_PART_CROSS_FLOW] < 0);
    s = dyn_state_zero();
    s.nu[5] = 0.2;
    dyn_forces_eval(v, &s, &f);
    ENSURE(f.part[DYN_YAW][DYN_PART_CROSS_FLOW] < 0);
    /* Pure sway at the centre gives no yaw moment (symmetric stations). */
    s = dyn_state_zero();
    s.nu[1] = 0.5;
    dyn_forces_eval(v, &s, &f);
    ENSURE_NEAR(f.part[DYN_YAW][DYN_PART_CROSS_FLOW], 0, 1e-9);
    /* Cross-flow magnitude for pure sway: rho/2 Cdy H L v^2 (11 equal
     * stations, trapezoid exact for a constant). */
    ENSURE_NEAR(f.part[DYN_SWAY][DYN_PART_CROSS_FLOW], -1025.0 / 2 * 0.5 * 0.53 * 5.3 * 0.25,
                1e-9);
    /* Hydrostatics restore pitch and roll (CG below CB). */
    s = dyn_state_zero();
    dyn_state_set_euler(&s, 0, 10 * DYN_DEG, 0);
    dyn_forces_eval(v, &s, &f);
    ENSURE_NEAR(f.part[DYN_PITCH][DYN_PART_HYDROSTATIC], -0.061 * 53400 * sin(10 * DYN_DEG),
                1e-9);
    dyn_state_set_euler(&s, 10 * DYN_DEG, 0, 0);
    dyn_forces_eval(v, &s, &f);
    ENSURE_NEAR(f.part[DYN_ROLL][DYN_PART_HYDROSTATIC], -0.061 * 53400 * sin(10 * DYN_DEG),
                1e-9);
    return 0;
}

/* Signs of the data set (vehicle-model.md section 1): +rudder turns to
 * port, +stern dives, +bow planes raise the nose. */
static int test_control_signs(void)
{
    dyn_state s = trim_state(1.5, 1193.66);
    dyn_command c = {{15 * DYN_DEG, 0, 0, 0, 1193.66}};
    s.act[0] = c.act[0];
    run(test_vehicle(), &s, &c, 0.01, 10, DYN_RK4);
    double phi, th, psi;
    dyn_state_euler(&s, &phi, &th, &psi);
    ENSURE(psi < -5 * DYN_DEG);
    ENSURE(s.pos[1] < 0);

    s = trim_state(1.5, 1193.66);
    dyn_command c2 = {{0, 10 * DYN_DEG, 0, 0, 1193.66}};
    run(test_vehicle(), &s, &c2, 0.01, 10, DYN_RK4);
    dyn_state_euler(&s, &phi, &th, &psi);
    ENSURE(th < -2 * DYN_DEG);
    ENSURE(s.pos[2] > 10.5);

    s = trim_state(1.5, 1193.66);
    dyn_command c3 = {{0, 0, 10 * DYN_DEG, 10 * DYN_DEG, 1193.66}};
    run(test_vehicle(), &s, &c3, 0.01, 5, DYN_RK4);
    dyn_state_euler(&s, &phi, &th, &psi);
    ENSURE(th > 0.2 * DYN_DEG); /* weak: 0.49 deg after 5 s at 1.5 m/s */
    ENSURE(s.pos[2] < 9.95);    /* and the vehicle rises */
    return 0;
}

/* Actuators follow their commands with a first-order lag (T = 0.1 s), and
 * the forces see the value clamped at the limit. */
static int test_actuator_lag_and_limit(void)
{
    dyn_state s = trim_state(1.5, 1193.66);
    dyn_command c = {{40 * DYN_DEG, 0, 0, 0, 1193.66}};
    run(test_vehicle(), &s, &c, 0.001, 0.1, DYN_RK4);
    ENSURE_NEAR(s.act[0], 40 * DYN_DEG * (1 - exp(-1)), 1e-9);
    dyn_kin k;
    run(test_vehicle(), &s, &c, 0.001, 1.0, DYN_RK4);
    dyn_kin_prepare(test_vehicle(), &s, NULL, &k);
    ENSURE_NEAR(k.act[0], 20 * DYN_DEG, 1e-15);
    ENSURE(s.act[0] > 39 * DYN_DEG);
    return 0;
}

/* Equations evaluated in any order (as six workers would) give the same bits. */
static void eval_reversed(void *ctx, const dyn_vehicle *v, const dyn_kin *k,
                          double parts[DYN_AXIS_COUNT][DYN_PART_COUNT])
{
    (void)ctx;
    for (int a = DYN_AXIS_COUNT - 1; a >= 0; a--)
        dyn_equation_eval(v, k, (dyn_axis)a, parts[a]);
}

static int test_equation_order_does_not_change_bits(void)
{
    dyn_state a = trim_state(1.5, 1193.66), b = a;
    dyn_command c = {{10 * DYN_DEG, -5 * DYN_DEG, 2 * DYN_DEG, 2 * DYN_DEG, 1300}};
    dyn_env env = {.current = {0.1, -0.2, 0.01}};
    for (int i = 0; i < 2000; i++) {
        dyn_step(test_vehicle(), &a, &c, &env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL);
        dyn_step(test_vehicle(), &b, &c, &env, 0.01, DYN_RK4, NULL, eval_reversed, NULL, NULL);
    }
    ENSURE(dyn_state_hash(&a, 0) == dyn_state_hash(&b, 0));
    ENSURE(memcmp(&a, &b, sizeof a) == 0);
    return 0;
}

/* A uniform current carries the vehicle with the water: with no relative
 * motion there is no force, and the vehicle drifts at the current. */
static int test_current_drifts_vehicle(void)
{
    dyn_state s = dyn_state_zero();
    s.pos[2] = 20;
    dyn_command c = {{0, 0, 0, 0, 0}};
    dyn_env env = {.current = {0.5, 0.25, 0}};
    for (int i = 0; i < 1000; i++)
        ENSURE(dyn_step(test_vehicle(), &s, &c, &env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL) == DYN_OK);
    ENSURE_NEAR(s.pos[0], 5.0, 1e-9);
    ENSURE_NEAR(s.pos[1], 2.5, 1e-9);
    ENSURE_NEAR(s.pos[2], 20, 1e-9);
    double cb[3];
    dyn_state_set_euler(&s, 0, 0, DYN_PI / 2);
    dyn_current_body(&s, &env, cb);
    ENSURE_NEAR(cb[0], 0.25, 1e-12);  /* heading east: the east current is ahead */
    ENSURE_NEAR(cb[1], -0.5, 1e-12);  /* the north current comes from port */
    return 0;
}

static int test_nonfinite_state_is_reported(void)
{
    dyn_state s = trim_state(1.5, 1193.66);
    dyn_command c = {{0, 0, 0, 0, 1193.66}};
    dyn_env env = {.current = {0, 0, 0}};
    dyn_error err;
    s.nu[1] = NAN;
    dyn_state before = s;
    ENSURE(dyn_step(test_vehicle(), &s, &c, &env, 0.01, DYN_RK4, NULL, NULL, NULL, &err) == DYN_NONFINITE);
    ENSURE(strstr(err.msg, "v (NaN)") != NULL);
    ENSURE(memcmp(&s, &before, sizeof s) == 0);
    /* An overflow inside the forces names its equation and part. */
    s = trim_state(1e160, 0);
    ENSURE(dyn_step(test_vehicle(), &s, &c, &env, 0.01, DYN_RK4, NULL, NULL, NULL, &err) == DYN_NONFINITE);
    ENSURE(strstr(err.msg, "surge equation") != NULL);
    return 0;
}

const test_case test_dynamics_cases[] = {
    {"mass_matrix_matches_reference", test_mass_matrix_matches_reference},
    {"mass_inverse_times_matrix_is_identity", test_mass_inverse_times_matrix_is_identity},
    {"invert_refuses_singular", test_invert_refuses_singular},
    {"singular_mass_matrix_is_an_error", test_singular_mass_matrix_is_an_error},
    {"straight_run_at_trim_holds_speed", test_straight_run_at_trim_holds_speed},
    {"torque_free_body_conserves_energy_and_momentum",
     test_torque_free_body_conserves_energy_and_momentum},
    {"rk4_converges_at_fourth_order", test_rk4_converges_at_fourth_order},
    {"euler_converges_at_first_order", test_euler_converges_at_first_order},
    {"attitude_extraction_round_trips", test_attitude_extraction_round_trips},
    {"force_signs", test_force_signs},
    {"control_signs", test_control_signs},
    {"actuator_lag_and_limit", test_actuator_lag_and_limit},
    {"equation_order_does_not_change_bits", test_equation_order_does_not_change_bits},
    {"current_drifts_vehicle", test_current_drifts_vehicle},
    {"nonfinite_state_is_reported", test_nonfinite_state_is_reported},
    {NULL, NULL},
};
