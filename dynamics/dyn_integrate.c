/* SPDX-License-Identifier: MIT
 * Kinematics and the three integrators.
 *
 * Attitude is a unit quaternion integrated as part of the ODE and
 * re-normalised after every step, so the vehicle can loop, stand on its nose
 * or roll over without the Euler-angle singularity; Euler angles are only
 * extracted for output. The actuator lags are in the same ODE and use the
 * same integrator as the vehicle (vehicle-model.md section 3). */
#include "dyn.h"
#include "dyn_constraints.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char *dyn_integrator_name(dyn_integrator i)
{
    static const char *const n[] = {"euler", "modified-euler", "rk4"};
    return i >= 0 && i < DYN_INTEGRATOR_COUNT ? n[i] : "?";
}

dyn_integrator dyn_integrator_find(const char *name)
{
    for (int i = 0; i < DYN_INTEGRATOR_COUNT; i++)
        if (strcmp(name, dyn_integrator_name((dyn_integrator)i)) == 0)
            return (dyn_integrator)i;
    return DYN_INTEGRATOR_COUNT;
}

int dyn_integrator_stages(dyn_integrator i) { return i == DYN_RK4 ? 4 : 1; }

static void eval_serial(void *ctx, const dyn_vehicle *v, const dyn_kin *k,
                        double parts[DYN_AXIS_COUNT][DYN_PART_COUNT])
{
    (void)ctx;
    dyn_equations_all(v, k, parts);
}

/* Kinematics: world velocity = R nu_r + current (the vehicle moves with
 * the water); quaternion rate = q (x) (0, omega) / 2; actuator lags. */
static void kinematics(const dyn_vehicle *v, const dyn_state *s, const dyn_command *cmd,
                       const dyn_env *env, dyn_deriv *d)
{
    double R[3][3];
    dyn_state_rotation(s, R);
    for (int i = 0; i < 3; i++)
        d->pos_dot[i] = R[i][0] * s->nu[0] + R[i][1] * s->nu[1] + R[i][2] * s->nu[2] +
                        env->current[i];
    const double w = s->quat[0], x = s->quat[1], y = s->quat[2], z = s->quat[3];
    const double p = s->nu[3], q = s->nu[4], r = s->nu[5];
    d->quat_dot[0] = 0.5 * (-x * p - y * q - z * r);
    d->quat_dot[1] = 0.5 * (w * p + y * r - z * q);
    d->quat_dot[2] = 0.5 * (w * q + z * p - x * r);
    d->quat_dot[3] = 0.5 * (w * r + x * q - y * p);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        d->act_dot[a] = (cmd->act[a] - s->act[a]) * v->act_rate[a];
}

void dyn_derivative(const dyn_vehicle *v, const dyn_state *s, const dyn_command *cmd,
                    const dyn_env *env, dyn_deriv *d, dyn_forces *f, dyn_equations_fn *eq,
                    void *eq_ctx)
{
    dyn_forces local;
    dyn_forces *F = f ? f : &local;
    dyn_env held;
    if (env && env->current_fn) {
        held = *env;
        env->current_fn(env->current_ctx, env->t, s->pos, held.current);
        held.current_fn = NULL;
        env = &held;
    }
    dyn_kin k;
    dyn_kin_prepare(v, s, env, &k);
    (eq ? eq : eval_serial)(eq_ctx, v, &k, F->part);
    dyn_forces_finish(v, F);
    F->contacts = k.contacts;
    memcpy(d->nu_dot, F->nu_dot, sizeof d->nu_dot);
    kinematics(v, s, cmd, env, d);
}

/* y = s + h * d, component by component. */
static void axpy(dyn_state *y, const dyn_state *s, double h, const dyn_deriv *d)
{
    for (int i = 0; i < 3; i++)
        y->pos[i] = s->pos[i] + h * d->pos_dot[i];
    for (int i = 0; i < 4; i++)
        y->quat[i] = s->quat[i] + h * d->quat_dot[i];
    for (int i = 0; i < 6; i++)
        y->nu[i] = s->nu[i] + h * d->nu_dot[i];
    for (int i = 0; i < DYN_ACT_COUNT; i++)
        y->act[i] = s->act[i] + h * d->act_dot[i];
}

static void normalise_quat(dyn_state *s)
{
    const double n = sqrt(s->quat[0] * s->quat[0] + s->quat[1] * s->quat[1] +
                          s->quat[2] * s->quat[2] + s->quat[3] * s->quat[3]);
    for (int i = 0; i < 4; i++)
        s->quat[i] /= n;
}

/* q (x) r, Hamilton product. */
static void quat_mul(const double a[4], const double b[4], double out[4])
{
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* The thesis's Fig 6.11 and its incremental H-matrix (Fig 6.12): velocities
 * first (v1 = v0 + a0 dt), then the body-frame position and angle change
 * dx = v1 dt + a0 dt^2 / 2 applied to the H-matrix from the body side. The
 * angle change is applied as one rotation about its axis (the thesis rotated
 * yaw, pitch, roll in turn; for small steps they agree). */
static void step_modified_euler(const dyn_vehicle *v, dyn_state *s, const dyn_deriv *d,
                                const dyn_env *env, double dt)
{
    (void)v;
    double dx[6];
    double R[3][3];
    dyn_state_rotation(s, R);
    for (int i = 0; i < 6; i++) {
        const double v1 = s->nu[i] + dt * d->nu_dot[i];
        dx[i] = dt * v1 + dt * dt * d->nu_dot[i] / 2;
        s->nu[i] = v1;
    }
    for (int i = 0; i < 3; i++)
        s->pos[i] += R[i][0] * dx[0] + R[i][1] * dx[1] + R[i][2] * dx[2] + dt * env->current[i];
    const double ang = sqrt(dx[3] * dx[3] + dx[4] * dx[4] + dx[5] * dx[5]);
    double dq[4] = {1, 0, 0, 0};
    if (ang > 0) {
        const double sh = sin(ang / 2) / ang;
        dq[0] = cos(ang / 2);
        dq[1] = dx[3] * sh;
        dq[2] = dx[4] * sh;
        dq[3] = dx[5] * sh;
    }
    double q1[4];
    quat_mul(s->quat, dq, q1);
    memcpy(s->quat, q1, sizeof q1);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        s->act[a] += dt * d->act_dot[a];
}

/* x - x is 0 for a finite x and NaN for an inf or a NaN (no compiler may
 * fold it without -ffinite-math-only), so one sum tests every component
 * without a branch per component. */
static int state_finite(const dyn_state *s)
{
    const double *x = (const double *)s;
    double z = 0;
    for (size_t i = 0; i < sizeof *s / sizeof(double); i++)
        z += x[i] - x[i];
    return z == 0;
}

/* Name the first non-finite term of an evaluation, or 0 when all are finite.
 * A non-finite part makes its tau non-finite and, through M^-1 (0 times
 * inf is NaN too), every acceleration: six checks find a blow-up, the
 * search through the parts runs only then. */
static int blame_forces(const dyn_forces *f, const char *stage, dyn_error *err)
{
    double z = 0;
    for (int a = 0; a < DYN_AXIS_COUNT; a++)
        z += f->nu_dot[a] - f->nu_dot[a];
    if (z == 0)
        return 0;
    for (int a = 0; a < DYN_AXIS_COUNT; a++) {
        for (int p = 0; p < DYN_PART_COUNT; p++) {
            if (!isfinite(f->part[a][p])) {
                if (err)
                    snprintf(err->msg, sizeof err->msg,
                             "non-finite %s term of the %s equation (%s)",
                             dyn_part_name((dyn_part)p), dyn_axis_name((dyn_axis)a), stage);
                return 1;
            }
        }
    }
    for (int a = 0; a < DYN_AXIS_COUNT; a++) {
        if (!isfinite(f->nu_dot[a])) {
            if (err)
                snprintf(err->msg, sizeof err->msg,
                         "non-finite %s acceleration from M^-1 tau (%s)",
                         dyn_axis_name((dyn_axis)a), stage);
            return 1;
        }
    }
    return 0;
}

static void blame_state(const dyn_state *s, const char *what, dyn_error *err)
{
    static const char *const names[] = {"x", "y", "z", "q0", "q1", "q2", "q3", "u", "v",
                                        "w", "p", "q", "r", "rudder", "stern", "bow_port",
                                        "bow_stbd", "rpm"};
    const double *x = (const double *)s;
    for (size_t i = 0; i < sizeof *s / sizeof(double); i++) {
        if (!isfinite(x[i])) {
            if (err)
                snprintf(err->msg, sizeof err->msg, "non-finite %s (%s) in %s", names[i],
                         isnan(x[i]) ? "NaN" : "inf", what);
            return;
        }
    }
}

void dyn_env_current_at(const dyn_env *env, double t, const double pos[3], double out[3])
{
    if (env && env->current_fn) {
        env->current_fn(env->current_ctx, t, pos, out);
        return;
    }
    for (int i = 0; i < 3; i++)
        out[i] = env ? env->current[i] : 0.0;
}

/* The world the step is taken in: env itself, or, with a current field, a
 * copy holding the field's current at the step's start. */
static const dyn_env *step_env(dyn_stepper *st, const dyn_env *env)
{
    return st->held ? &st->env : env;
}

void dyn_stepper_begin(dyn_stepper *st, const dyn_vehicle *v, const dyn_state *s,
                       const dyn_env *env)
{
    st->held = env && env->current_fn;
    if (st->held) {
        st->env = *env;
        env->current_fn(env->current_ctx, env->t, s->pos, st->env.current);
        st->env.current_fn = NULL;
        env = &st->env;
    }
    st->s0 = *s;
    st->y = *s;
    st->stage = 0;
    dyn_kin_prepare(v, &st->y, env, &st->kin);
}

/* The contact set without the unused tail of c[] (usually all of it). */
static void contacts_copy(dyn_contact_set *dst, const dyn_contact_set *src)
{
    dst->count = src->count;
    dst->features = src->features;
    dst->kept = src->kept;
    for (int i = 0; i < src->kept; i++)
        dst->c[i] = src->c[i];
}

/* The first stage's forces kept for display: the same, field by field. */
static void forces_copy(dyn_forces *dst, const dyn_forces *src)
{
    memcpy(dst->part, src->part, sizeof dst->part);
    memcpy(dst->tau, src->tau, sizeof dst->tau);
    memcpy(dst->nu_dot, src->nu_dot, sizeof dst->nu_dot);
    contacts_copy(&dst->contacts, &src->contacts);
}

static const char *const stage_names[4] = {"first stage", "rk4 stage 2", "rk4 stage 3",
                                           "rk4 stage 4"};

dyn_status dyn_stepper_stage(dyn_stepper *st, const dyn_vehicle *v, const dyn_command *cmd,
                             const dyn_env *env, double dt, dyn_integrator integ,
                             dyn_error *err)
{
    env = step_env(st, env);
    const int k = st->stage;
    dyn_forces_finish(v, &st->f);
    contacts_copy(&st->f.contacts, &st->kin.contacts);
    if (blame_forces(&st->f, stage_names[k & 3], err))
        return DYN_NONFINITE;
    if (k == 0)
        forces_copy(&st->f0, &st->f);
    dyn_deriv *d = &st->k[k];
    memcpy(d->nu_dot, st->f.nu_dot, sizeof d->nu_dot);
    kinematics(v, &st->y, cmd, env, d);
    st->stage = k + 1;
    if (integ == DYN_RK4 && st->stage < 4) {
        /* Classical RK4 stage points: s0 + dt/2 k1, s0 + dt/2 k2, s0 + dt k3. */
        axpy(&st->y, &st->s0, st->stage == 3 ? dt : dt / 2, d);
        dyn_kin_prepare(v, &st->y, env, &st->kin);
    }
    return DYN_OK;
}

dyn_status dyn_stepper_finish(dyn_stepper *st, const dyn_vehicle *v, const dyn_env *env,
                              double dt, dyn_integrator integ, dyn_state *out,
                              dyn_forces *forces_out, dyn_error *err)
{
    env = step_env(st, env);
    dyn_state y = st->s0;
    switch (integ) {
    case DYN_EULER:
        axpy(&y, &st->s0, dt, &st->k[0]);
        break;
    case DYN_MODIFIED_EULER:
        step_modified_euler(v, &y, &st->k[0], env, dt);
        break;
    case DYN_RK4: {
        /* Weighted sum in a fixed order: (k1 + 2 k2 + 2 k3 + k4) / 6. */
        dyn_deriv sum;
        const double *a = (const double *)&st->k[0], *b = (const double *)&st->k[1],
                     *c = (const double *)&st->k[2], *e = (const double *)&st->k[3];
        double *o = (double *)&sum;
        for (size_t i = 0; i < sizeof sum / sizeof(double); i++)
            o[i] = (a[i] + 2 * b[i] + 2 * c[i] + e[i]) / 6;
        axpy(&y, &st->s0, dt, &sum);
        break;
    }
    default:
        if (err)
            snprintf(err->msg, sizeof err->msg, "unknown integrator %d", (int)integ);
        return DYN_NONFINITE;
    }
    normalise_quat(&y);
    if (!state_finite(&y)) {
        blame_state(&y, "the new state", err);
        return DYN_NONFINITE;
    }
    /* Constrained worlds: the contact solver (position correction and
     * impulses, docs/constraints.md "Hard contacts"). */
    dyn_floor_sample under = {0};
    if (env && dyn_env_constrained(env))
        dyn_constraints_project(v, env, &st->s0, &y, forces_out ? &under : NULL);
    *out = y;
    if (forces_out) {
        forces_copy(forces_out, &st->f0);
        forces_out->floor = under;
    }
    return DYN_OK;
}

dyn_status dyn_step(const dyn_vehicle *v, dyn_state *s, const dyn_command *cmd,
                    const dyn_env *env, double dt, dyn_integrator integ, dyn_forces *forces_out,
                    dyn_equations_fn *eq, void *eq_ctx, dyn_error *err)
{
    if (!state_finite(s)) {
        blame_state(s, "the state before the step", err);
        return DYN_NONFINITE;
    }
    if (integ < 0 || integ >= DYN_INTEGRATOR_COUNT) {
        if (err)
            snprintf(err->msg, sizeof err->msg, "unknown integrator %d", (int)integ);
        return DYN_NONFINITE;
    }
    dyn_stepper st;
    dyn_stepper_begin(&st, v, s, env);
    const int stages = dyn_integrator_stages(integ);
    for (int k = 0; k < stages; k++) {
        (eq ? eq : eval_serial)(eq_ctx, v, &st.kin, st.f.part);
        if (dyn_stepper_stage(&st, v, cmd, env, dt, integ, err) != DYN_OK)
            return DYN_NONFINITE;
    }
    return dyn_stepper_finish(&st, v, env, dt, integ, s, forces_out, err);
}
