/* SPDX-License-Identifier: MIT
 * The autopilot: sliding-mode (or PID) steering, diving, bow planes and
 * speed on the navigator's measurements, at the update rate, with the fin
 * and propeller limits respected (docs/autonomy.md). */
#include "gnc.h"

#include <math.h>
#include <string.h>

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
static double sat(double x) { return clampd(x, -1.0, 1.0); }
static double wrap_pi(double a) { return atan2(sin(a), cos(a)); }

int gnc_autopilot_init(gnc_autopilot *a, const dyn_vehicle *v, gnc_law law, double U0,
                       gnc_error *err)
{
    memset(a, 0, sizeof *a);
    a->law = law;
    a->v = v;
    if (U0 < 0.3)
        U0 = 0.3;
    if (gnc_design_make(v, U0, &a->d, err) != 0)
        return -1;
    a->designed = 1;
    return 0;
}

/* The design follows the commanded speed (a design failure keeps the old). */
static void redesign_for(gnc_autopilot *a, double u)
{
    double U = u < 0.3 ? 0.3 : u;
    if (a->designed && fabs(U - a->d.U) <= 0.05)
        return;
    gnc_design d;
    gnc_error err;
    if (gnc_design_make(a->v, U, &d, &err) == 0) {
        a->d = d;
        a->designed = 1;
    }
}

static double smc_loop(const gnc_smc_loop *l, const double e[3], double *sigma)
{
    *sigma = l->s[0] * e[0] + l->s[1] * e[1] + l->s[2] * e[2];
    return -(l->k[0] * e[0] + l->k[1] * e[1] + l->k[2] * e[2]) - l->eta * sat(*sigma / l->phi);
}

/* A moving heading reference (a loiter circle) is a steady turn at r_ref:
 * x_ref = (kappa r_ref, r_ref, psi_ref), held by the rudder r_ref / K. */
static double steer_smc(gnc_autopilot *a, const gnc_meas *m, double e_psi, double r_ref)
{
    const gnc_design *d = &a->d;
    const double e[3] = {m->nu[1] - d->turn_kappa * r_ref, m->nu[5] - r_ref, e_psi};
    return r_ref / d->nomoto_K + smc_loop(&d->steer, e, &a->sigma_steer);
}

/* PID: anti-windup by conditional integration (the integral stops while
 * the rudder is saturated in the direction it would push) and a clamp of
 * the integral's share to half the fin's range. */
static double steer_pid(gnc_autopilot *a, const gnc_meas *m, double e_psi, double r_ref,
                        double dt, double lim)
{
    const gnc_design *d = &a->d;
    const double e = -e_psi; /* psi_ref - psi */
    double u = (r_ref + d->pid_h_kp * e + d->pid_h_ki * a->int_psi -
                d->pid_h_kd * (m->nu[5] - r_ref)) /
               d->nomoto_K;
    const int saturated = fabs(u) >= lim && (u > 0) == (e / d->nomoto_K > 0);
    if (!saturated)
        a->int_psi += e * dt;
    const double imax = fabs(0.5 * lim * d->nomoto_K / (d->pid_h_ki > 0 ? d->pid_h_ki : 1));
    a->int_psi = clampd(a->int_psi, -imax, imax);
    a->sigma_steer = e;
    return u;
}

static double dive_smc(gnc_autopilot *a, const gnc_meas *m, double e_z, double theta_max)
{
    const gnc_smc_loop *l = &a->d.dive;
    const double zmax = fabs(l->s[1] / l->s[2]) * theta_max;
    const double e[3] = {m->nu[4], m->theta, clampd(e_z, -zmax, zmax)};
    return smc_loop(l, e, &a->sigma_dive);
}

static double dive_pid(gnc_autopilot *a, const gnc_meas *m, double e_z, double dt,
                       double theta_max)
{
    const gnc_design *d = &a->d;
    /* e_z = z - z_ref > 0: too deep, pitch up. */
    double th_ref = d->pid_z_kp * e_z + d->pid_z_ki * a->int_z;
    const int saturated = fabs(th_ref) >= theta_max && (th_ref > 0) == (e_z > 0);
    if (!saturated)
        a->int_z += e_z * dt;
    const double imax = 0.5 * theta_max / (d->pid_z_ki > 0 ? d->pid_z_ki : 1);
    a->int_z = clampd(a->int_z, -imax, imax);
    th_ref = clampd(th_ref, -theta_max, theta_max);
    a->sigma_dive = e_z;
    return -(d->pid_th_k * (m->theta - th_ref) + d->pid_q_k * m->nu[4]);
}

/* Bow planes, on their own loop: the depth rate through the heave force,
 * sigma_b = z_dot - z_dot_ref, the reaching law of the heave equation
 * with its equivalent control left to the stern planes' loop. */
static double bow_planes(gnc_autopilot *a, const gnc_meas *m, double e_z, double theta_max)
{
    const gnc_design *d = &a->d;
    const double zdot = m->R[2][0] * m->nu[0] + m->R[2][1] * m->nu[1] + m->R[2][2] * m->nu[2];
    const double zmax = d->U * sin(theta_max);
    const double zdot_ref = clampd(-d->bow_lambda * e_z, -zmax, zmax);
    a->sigma_bow = zdot - zdot_ref;
    /* m w_dot = Zb db = -m eta sat(sigma / phi) */
    return -d->heave_m * d->bow_eta * sat(a->sigma_bow / d->bow_phi) / d->heave_zb;
}

/* Speed: the surge equation m11 u_dot = X_rest + r2 u^2 Cd0 (eta|eta| - 1)
 * solved for the advance ratio eta that gives u_dot = -eta_u sat(e / phi). */
static double speed_rpm(gnc_autopilot *a, const gnc_meas *m, const dyn_command *cmd,
                        double u_ref)
{
    const dyn_vehicle *v = a->v;
    const double *p = v->p;
    const double u = m->nu[0], vv = m->nu[1], w = m->nu[2], q = m->nu[4], r = m->nu[5];
    const double ue = u > 0.2 ? u : 0.2;
    const double dr = cmd->act[DYN_ACT_RUDDER], ds = cmd->act[DYN_ACT_STERN];
    const double x_rest = v->mass * (vv * r - w * q) + v->r3 * (p[DYN_P_Xwq] * w * q + p[DYN_P_Xvr] * vv * r) +
                          v->r2 * (p[DYN_P_Xvv] * vv * vv + p[DYN_P_Xww] * w * w) +
                          v->r2 * ue * ue * (p[DYN_P_Xdsds] * ds * ds + p[DYN_P_Xdrdr] * dr * dr);
    a->sigma_speed = u - u_ref;
    const double udot = -a->d.speed_eta * sat(a->sigma_speed / a->d.speed_phi);
    const double denom = v->r2 * ue * ue * p[DYN_P_Cd0];
    double y = 1.0;
    if (fabs(denom) > 0)
        y = 1.0 + (a->d.surge_m * udot - x_rest) / denom;
    const double eta = y >= 0 ? sqrt(y) : -sqrt(-y);
    const double rpm = eta * ue / 0.012 * 60.0 / (2.0 * DYN_PI);
    return clampd(rpm, 0.0, v->act_max[DYN_ACT_RPM]);
}

void gnc_autopilot_update(gnc_autopilot *a, const gnc_meas *m, const gnc_ref *ref, double dt,
                          dyn_command *cmd)
{
    const dyn_vehicle *v = a->v;
    if (ref->stop) {
        memset(cmd, 0, sizeof *cmd);
        a->int_psi = a->int_z = 0;
        return;
    }
    redesign_for(a, ref->u);
    const gnc_design *d = &a->d;
    const double lr = v->act_max[DYN_ACT_RUDDER], ls = v->act_max[DYN_ACT_STERN],
                 lb = v->act_max[DYN_ACT_BOW_PORT];
    const double e_psi = clampd(wrap_pi(m->psi - ref->psi), -d->psi_err_max, d->psi_err_max);
    const double e_z = m->depth - ref->z;
    const double th_max = ref->theta_max > 0 ? ref->theta_max : d->theta_max;
    double rud, stern;
    if (a->law == GNC_LAW_PID) {
        rud = steer_pid(a, m, e_psi, ref->r, dt, lr);
        stern = dive_pid(a, m, e_z, dt, th_max);
    } else {
        rud = steer_smc(a, m, e_psi, ref->r);
        stern = dive_smc(a, m, e_z, th_max);
    }
    const double bow = clampd(bow_planes(a, m, e_z, th_max), -lb, lb);
    cmd->act[DYN_ACT_RUDDER] = clampd(rud, -lr, lr);
    cmd->act[DYN_ACT_STERN] = clampd(stern, -ls, ls);
    cmd->act[DYN_ACT_BOW_PORT] = bow;
    cmd->act[DYN_ACT_BOW_STBD] = bow;
    cmd->act[DYN_ACT_RPM] = speed_rpm(a, m, cmd, ref->u);
}
