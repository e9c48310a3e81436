/* SPDX-License-Identifier: MIT
 * Step responses of the autopilot on the full nonlinear vehicle: the
 * figures docs/autonomy.md tabulates for the sliding-mode and PID laws
 * (rise time, overshoot, settling time, fin activity). */
#include "gnc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define RESP_DT 0.01
#define RESP_EVERY 10 /* 10 Hz */
#define RESP_DEPTH 50.0
#define HYST (0.5 * DYN_DEG)

/* Direction changes of a fin with hysteresis: a reversal is a move of more
 * than HYST back from the extreme reached since the last one. */
typedef struct fin_track {
    double extreme, last;
    int dir, reversals;
    double travel, max;
    int started;
} fin_track;

static void fin_note(fin_track *f, double x)
{
    if (!f->started) {
        f->extreme = f->last = x;
        f->started = 1;
        return;
    }
    f->travel += fabs(x - f->last);
    f->last = x;
    if (fabs(x) > f->max)
        f->max = fabs(x);
    if (f->dir == 0) {
        if (fabs(x - f->extreme) > HYST) {
            f->dir = x > f->extreme ? 1 : -1;
            f->extreme = x;
        }
    } else if ((x - f->extreme) * f->dir > 0) {
        f->extreme = x;
    } else if ((f->extreme - x) * f->dir > HYST) {
        f->reversals++;
        f->dir = -f->dir;
        f->extreme = x;
    }
}

int gnc_step_response(const dyn_vehicle *v, gnc_law law, gnc_response_kind kind, double U,
                      double step, double seconds, gnc_response *out, gnc_error *err)
{
    memset(out, 0, sizeof *out);
    out->step = step;
    gnc_autopilot ap;
    if (gnc_autopilot_init(&ap, v, law, U, err) != 0)
        return -1;
    dyn_state s = dyn_state_zero();
    s.pos[2] = RESP_DEPTH;
    s.nu[0] = U;
    s.act[DYN_ACT_RPM] = gnc_trim_rpm(U);
    dyn_command cmd = {{0}};
    cmd.act[DYN_ACT_RPM] = s.act[DYN_ACT_RPM];
    dyn_env env; /* the open world */
    memset(&env, 0, sizeof env);
    gnc_ref ref = {.psi = 0, .z = RESP_DEPTH, .u = U};
    if (kind == GNC_RESPONSE_HEADING)
        ref.psi = step;
    else
        ref.z = RESP_DEPTH + step;
    fin_track fin = {0}, bow = {0};
    const long n_total = lround(seconds / RESP_DT);
    double t10 = -1, t90 = -1, peak = 0, psi_prev = 0;
    const double band = 0.02 * fabs(step);
    double psi_c = 0;
    for (long n = 0; n <= n_total; n++) {
        const double t = (double)n * RESP_DT;
        double y;
        if (kind == GNC_RESPONSE_HEADING) {
            double psi;
            dyn_state_euler(&s, NULL, NULL, &psi);
            psi_c = dyn_angle_unwrap(psi_prev, psi);
            psi_prev = psi_c;
            y = psi_c;
        } else {
            y = s.pos[2] - RESP_DEPTH;
        }
        const double frac = y / step;
        if (t10 < 0 && frac >= 0.1)
            t10 = t;
        if (t90 < 0 && frac >= 0.9)
            t90 = t;
        if (frac - 1.0 > peak)
            peak = frac - 1.0;
        if (fabs(y - step) > band)
            out->settle_s = t;
        out->final_err = y - step;
        fin_note(&fin, s.act[kind == GNC_RESPONSE_HEADING ? DYN_ACT_RUDDER : DYN_ACT_STERN]);
        fin_note(&bow, s.act[DYN_ACT_BOW_PORT]);
        if (n == n_total)
            break;
        if (n % RESP_EVERY == 0) {
            gnc_meas m;
            gnc_sense(&s, &env, &m);
            gnc_autopilot_update(&ap, &m, &ref, RESP_EVERY * RESP_DT, &cmd);
        }
        dyn_error derr;
        if (dyn_step(v, &s, &cmd, &env, RESP_DT, DYN_RK4, NULL, NULL, NULL, &derr) != DYN_OK) {
            snprintf(err->msg, sizeof err->msg, "step response: t = %.2f s: %.400s", t, derr.msg);
            return -1;
        }
    }
    out->rise_s = t10 >= 0 && t90 >= 0 ? t90 - t10 : -1;
    out->overshoot = 100.0 * peak;
    out->reversals = fin.reversals;
    out->fin_travel = fin.travel;
    out->fin_max = fin.max;
    out->bow_reversals = bow.reversals;
    return 0;
}
