/* SPDX-License-Identifier: MIT
 * The autopilot's design: linear models of the vehicle at the commanded
 * speed, taken from the vehicle file's coefficients, and the gains of the
 * sliding-mode and PID laws on them (docs/autonomy.md, "Design").
 *
 * Healey & Lienard (1993) decouple the vehicle into steering (v, r, psi;
 * rudder), diving (q, theta, z; stern planes) and speed, linearised about
 * straight flight at U. Each loop's gains k place the closed-loop poles
 * {0, -p1, -p2}; the sliding surface s is the left eigenvector of
 * A - b k' for the zero pole, so that on sigma = s . x the remaining
 * dynamics have the poles p1, p2, and sigma_dot = (s . b)(u + k . x) is
 * driven to zero by -eta sat(sigma / phi). */
#include "gnc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Pole factors: the reduced dynamics' poles in units of U / L (the hull
 * lengths travelled per second), so a faster vehicle is designed faster and
 * a longer one slower. Chosen from the step-response tables of
 * docs/autonomy.md: faster poles saturate the fins for longer and ring. */
#define STEER_P1 0.60
#define STEER_P2 0.80
#define DIVE_P1 0.50
#define DIVE_P2 1.00
/* Boundary layers: sigma is in fin radians (s . b = 1), so phi is the fin
 * angle over which the switching term becomes linear, and eta / phi the
 * rate the surface is reached at inside it (below the actuator's 1/T_FIN
 * and the 10 Hz update). */
#define FIN_PHI (6.0 * DYN_DEG)
#define FIN_REACH 2.0 /* 1/s */
#define THETA_MAX (18.0 * DYN_DEG)
#define BOW_PHI 0.1 /* m/s */
#define RUDDER_USE 0.7 /* the turn rate a large heading step asks: at 70 % rudder */

const char *gnc_law_name(gnc_law law)
{
    return law == GNC_LAW_SMC ? "smc" : law == GNC_LAW_PID ? "pid" : "?";
}

gnc_law gnc_law_find(const char *name)
{
    for (int i = 0; i < GNC_LAW_COUNT; i++)
        if (strcmp(name, gnc_law_name((gnc_law)i)) == 0)
            return (gnc_law)i;
    return GNC_LAW_COUNT;
}

double gnc_trim_rpm(double u) { return u / 0.012 * 60.0 / (2.0 * DYN_PI); }

static void mat3_mul(double a[3][3], double b[3][3], double out[3][3])
{
    double r[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(out, r, sizeof r);
}

static void mat3_vec(double a[3][3], const double x[3], double out[3])
{
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2];
    memcpy(out, r, sizeof r);
}

/* Ackermann's formula: k' = e3' C^-1 phi(A), C = [b Ab A^2 b], phi the
 * desired characteristic polynomial s^3 + c2 s^2 + c1 s + c0. */
static int place_poles(gnc_smc_loop *l, gnc_error *err, const char *what)
{
    double Ab[3], A2b[3];
    mat3_vec(l->A, l->b, Ab);
    mat3_vec(l->A, Ab, A2b);
    double C[9];
    for (int i = 0; i < 3; i++) {
        C[i * 3 + 0] = l->b[i];
        C[i * 3 + 1] = Ab[i];
        C[i * 3 + 2] = A2b[i];
    }
    double Ci[9];
    if (dyn_mat_invert(3, C, Ci) != 0) {
        snprintf(err->msg, sizeof err->msg,
                 "%s: the vehicle's linear model is not controllable (its fin coefficients "
                 "give no authority)",
                 what);
        return -1;
    }
    const double p0 = l->poles[0], p1 = l->poles[1], p2 = l->poles[2];
    /* (s - p0)(s - p1)(s - p2) */
    const double c2 = -(p0 + p1 + p2), c1 = p0 * p1 + p0 * p2 + p1 * p2, c0 = -p0 * p1 * p2;
    double A2[3][3], A3[3][3], phi[3][3];
    mat3_mul(l->A, l->A, A2);
    mat3_mul(A2, l->A, A3);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            phi[i][j] = A3[i][j] + c2 * A2[i][j] + c1 * l->A[i][j] + (i == j ? c0 : 0);
    for (int j = 0; j < 3; j++)
        l->k[j] = Ci[6 + 0] * phi[0][j] + Ci[6 + 1] * phi[1][j] + Ci[6 + 2] * phi[2][j];
    /* s: orthogonal to every column of Ac = A - b k' (s' Ac = 0); the cross
     * product of the two columns that span the most. */
    double Ac[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Ac[i][j] = l->A[i][j] - l->b[i] * l->k[j];
    double best = 0, s[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++) {
            double ca[3] = {Ac[0][a], Ac[1][a], Ac[2][a]}, cb[3] = {Ac[0][b], Ac[1][b], Ac[2][b]};
            double x[3] = {ca[1] * cb[2] - ca[2] * cb[1], ca[2] * cb[0] - ca[0] * cb[2],
                           ca[0] * cb[1] - ca[1] * cb[0]};
            double n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
            if (n > best) {
                best = n;
                memcpy(s, x, sizeof s);
            }
        }
    const double sb = s[0] * l->b[0] + s[1] * l->b[1] + s[2] * l->b[2];
    if (!(best > 0) || !(fabs(sb) > 1e-12 * best) || !isfinite(sb)) {
        snprintf(err->msg, sizeof err->msg, "%s: no sliding surface (s . b = 0)", what);
        return -1;
    }
    for (int i = 0; i < 3; i++)
        l->s[i] = s[i] / sb;
    return 0;
}

/* Steering: (v, r) from the sway and yaw rows of the mass matrix and the
 * terms linear in v, r and the rudder at u = U; psi_dot = r. */
static int design_steer(const dyn_vehicle *v, double U, gnc_design *d, gnc_error *err)
{
    const double *p = v->p;
    const double m = v->mass, xg = p[DYN_P_xG];
    const double M2[4] = {v->mass_matrix[1][1], v->mass_matrix[1][5], v->mass_matrix[5][1],
                          v->mass_matrix[5][5]};
    double Mi[4];
    if (dyn_mat_invert(2, M2, Mi) != 0) {
        snprintf(err->msg, sizeof err->msg, "steering: singular sway-yaw mass matrix");
        return -1;
    }
    const double Yv = v->r2 * U * p[DYN_P_Yv], Yr = v->r3 * U * p[DYN_P_Yr] - m * U;
    const double Nv = v->r3 * U * p[DYN_P_Nv], Nr = v->r4 * U * p[DYN_P_Nr] - m * xg * U;
    const double Yd = v->r2 * U * U * p[DYN_P_Ydr], Nd = v->r3 * U * U * p[DYN_P_Ndr];
    gnc_smc_loop *l = &d->steer;
    memset(l, 0, sizeof *l);
    l->A[0][0] = Mi[0] * Yv + Mi[1] * Nv;
    l->A[0][1] = Mi[0] * Yr + Mi[1] * Nr;
    l->A[1][0] = Mi[2] * Yv + Mi[3] * Nv;
    l->A[1][1] = Mi[2] * Yr + Mi[3] * Nr;
    l->A[2][1] = 1;
    l->b[0] = Mi[0] * Yd + Mi[1] * Nd;
    l->b[1] = Mi[2] * Yd + Mi[3] * Nd;
    const double w = U / p[DYN_P_L];
    l->poles[0] = 0;
    l->poles[1] = -STEER_P1 * w;
    l->poles[2] = -STEER_P2 * w;
    if (place_poles(l, err, "steering") != 0)
        return -1;
    l->phi = FIN_PHI;
    l->eta = FIN_REACH * FIN_PHI;
    /* Steady turn per rudder angle: (v, r) = -A2^-1 b dr (Nomoto's K), and
     * the dominant time constant (Nomoto's T). */
    const double a = l->A[0][0], b = l->A[0][1], c = l->A[1][0], e = l->A[1][1];
    const double det = a * e - b * c;
    if (!(fabs(det) > 0)) {
        snprintf(err->msg, sizeof err->msg, "steering: the sway-yaw model has no steady turn");
        return -1;
    }
    const double vss = -(e * l->b[0] - b * l->b[1]) / det;
    const double rss = -(-c * l->b[0] + a * l->b[1]) / det;
    d->nomoto_K = rss;
    const double tr = a + e, disc = tr * tr - 4 * det;
    double lam_slow = disc >= 0 ? (tr + sqrt(disc)) / 2 : tr / 2;
    if (!(lam_slow < 0))
        lam_slow = -0.1; /* an unstable straight-line vehicle: the loop stabilises it */
    d->nomoto_T = -1.0 / lam_slow;
    const double dmax = v->act_max[DYN_ACT_RUDDER];
    d->r_max = fabs(rss) * RUDDER_USE * dmax;
    /* On sigma = 0 in a steady turn: s0 v + s1 r + s2 e_psi = 0 with
     * v = (vss / rss) r, so e_psi = -(s0 vss / rss + s1) r / s2. */
    const double kappa = vss / rss;
    d->turn_kappa = kappa;
    d->psi_err_max = fabs((l->s[0] * kappa + l->s[1]) / l->s[2]) * d->r_max;
    if (!isfinite(d->psi_err_max) || d->psi_err_max > DYN_PI)
        d->psi_err_max = DYN_PI;
    return 0;
}

/* Diving: the pitch equation with its damping and restoring moment, and
 * z_dot = -U theta (Healey & Lienard's three-state model; the heave
 * velocity is left to the robust term). */
static int design_dive(const dyn_vehicle *v, double U, gnc_design *d, gnc_error *err)
{
    const double *p = v->p;
    const double Iy = v->mass_matrix[4][4];
    const double Mq = v->r4 * U * p[DYN_P_Muq];
    const double Mth = -(p[DYN_P_zG] * p[DYN_P_W] - p[DYN_P_zB] * p[DYN_P_B]);
    const double Md = v->r3 * U * U * p[DYN_P_Mds];
    gnc_smc_loop *l = &d->dive;
    memset(l, 0, sizeof *l);
    l->A[0][0] = Mq / Iy;
    l->A[0][1] = Mth / Iy;
    l->A[1][0] = 1;
    l->A[2][1] = -U;
    l->b[0] = Md / Iy;
    const double w = U / p[DYN_P_L];
    l->poles[0] = 0;
    l->poles[1] = -DIVE_P1 * w;
    l->poles[2] = -DIVE_P2 * w;
    if (place_poles(l, err, "diving") != 0)
        return -1;
    l->phi = FIN_PHI;
    l->eta = FIN_REACH * FIN_PHI;
    d->theta_max = THETA_MAX;
    d->z_err_max = fabs(l->s[1] / l->s[2]) * d->theta_max;
    /* PID: PD on pitch placing s^2 + 2 zeta w s + w^2 with w the faster
     * dive pole, a depth PI outside it four times slower. */
    const double wt = DIVE_P2 * w * 2.0, zeta = 0.9;
    if (!(fabs(Md) > 0)) {
        snprintf(err->msg, sizeof err->msg, "diving: no stern-plane authority (Mds = 0)");
        return -1;
    }
    d->pid_q_k = (2 * zeta * wt * Iy + Mq) / Md;
    d->pid_th_k = (wt * wt * Iy + Mth) / Md;
    const double wz = wt / 4.0;
    d->pid_z_kp = wz / U;
    d->pid_z_ki = d->pid_z_kp * wz / 8.0;
    /* Bow planes: the heave equation (both planes together). */
    d->heave_m = v->mass_matrix[2][2];
    d->heave_zw = v->r2 * U * p[DYN_P_Zw];
    d->heave_zb = v->r2 * U * U * 2.0 * p[DYN_P_Zdb2];
    d->bow_lambda = DIVE_P1 * w;
    d->zdot_max = U * sin(THETA_MAX);
    d->bow_eta = fabs(d->heave_zb) * v->act_max[DYN_ACT_BOW_PORT] / d->heave_m;
    /* The planes' whole authority (eta, m/s^2) spread over a depth-rate
     * error of BOW_PHI: wide enough that they never chatter, the loop then
     * linear with the rate eta / phi. */
    d->bow_phi = BOW_PHI;
    return 0;
}

/* PID heading gains on Nomoto's model T r_dot + r = K dr: with
 * dr = (kp e + ki int e - kd r) / K the closed loop is
 * T s^3 + (1 + kd) s^2 + kp s + ki, placed at T (s + a)(s^2 + 2 zeta w s + w^2). */
static void design_pid_heading(const dyn_vehicle *v, double U, gnc_design *d)
{
    const double w = STEER_P2 * U / v->p[DYN_P_L], zeta = 0.9, a = w / 5.0, T = d->nomoto_T;
    d->pid_h_kd = T * (a + 2 * zeta * w) - 1.0;
    if (d->pid_h_kd < 0)
        d->pid_h_kd = 0;
    d->pid_h_kp = T * (2 * zeta * w * a + w * w);
    d->pid_h_ki = T * a * w * w;
}

int gnc_design_make(const dyn_vehicle *v, double U, gnc_design *d, gnc_error *err)
{
    memset(d, 0, sizeof *d);
    if (!(U >= 0.3) || !isfinite(U)) {
        snprintf(err->msg, sizeof err->msg, "autopilot design speed %g m/s: at least 0.3 m/s",
                 U);
        return -1;
    }
    d->U = U;
    d->u_max = v->act_max[DYN_ACT_RPM] * 0.012 * 2.0 * DYN_PI / 60.0;
    if (design_steer(v, U, d, err) != 0 || design_dive(v, U, d, err) != 0)
        return -1;
    design_pid_heading(v, U, d);
    d->surge_m = v->mass_matrix[0][0];
    d->speed_phi = 0.1;  /* m/s */
    d->speed_eta = 0.05; /* m/s^2 */
    return 0;
}
