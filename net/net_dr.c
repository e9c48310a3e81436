/* SPDX-License-Identifier: MIT
 * Dead reckoning (IEEE 1278.1-2012 Annex E): what every receiver computes
 * between two Entity State PDUs, and so what the sender computes too, to
 * know when the receivers' picture has drifted past the thresholds. */
#include "net.h"

#include <math.h>
#include <string.h>

/* The body-axis forms (6..9) are taken as their world forms: velocity and
 * acceleration arrive in world axes in every PDU, and over one update
 * interval the difference is second order in the turn rate. */
static int world_form(int algorithm) { return algorithm >= 6 && algorithm <= 9 ? algorithm - 4 : algorithm; }

/* The rotation of the body over dt at constant body rates w: exp([w]x dt),
 * Rodrigues' formula (the "DR matrix" of Annex E). */
static void body_turn(const double w[3], double dt, double m[9])
{
    const double wm = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    const double a = wm * dt;
    if (!(wm > 1e-12)) {
        static const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        memcpy(m, id, sizeof id);
        return;
    }
    const double x = w[0] / wm, y = w[1] / wm, z = w[2] / wm;
    const double c = cos(a), s = sin(a), k = 1 - c;
    m[0] = c + x * x * k;
    m[1] = x * y * k - z * s;
    m[2] = x * z * k + y * s;
    m[3] = y * x * k + z * s;
    m[4] = c + y * y * k;
    m[5] = y * z * k - x * s;
    m[6] = z * x * k - y * s;
    m[7] = z * y * k + x * s;
    m[8] = c + z * z * k;
}

void net_dr_at(const net_dr *d, double t, double pos[3], double rot[9])
{
    const int a = world_form(d->algorithm);
    const double dt = t - d->t0;
    const bool moves = a >= NET_DRM_FPW && a <= NET_DRM_FVW;
    const bool accel = a == NET_DRM_RVW || a == NET_DRM_FVW;
    const bool turns = a == NET_DRM_RPW || a == NET_DRM_RVW;
    for (int i = 0; i < 3; i++)
        pos[i] = d->pos[i] + (moves ? d->vel[i] * dt : 0) + (accel ? 0.5 * d->acc[i] * dt * dt : 0);
    if (!rot)
        return;
    if (!turns) {
        memcpy(rot, d->rot, sizeof d->rot);
        return;
    }
    double m[9];
    body_turn(d->w, dt, m);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            rot[i * 3 + j] = d->rot[i * 3] * m[j] + d->rot[i * 3 + 1] * m[3 + j] +
                             d->rot[i * 3 + 2] * m[6 + j];
}

bool net_dr_needs_update(const net_dr *d, double t, const double pos[3], const double rot[9],
                         double last_sent_t)
{
    /* A millionth of a second of slack so that a heartbeat due at exactly
     * 5 s of steps is not put off by one step's rounding. */
    if (t - last_sent_t >= NET_HEARTBEAT_S - 1e-6)
        return true;
    double p[3], r[9];
    net_dr_at(d, t, p, r);
    const double dx = p[0] - pos[0], dy = p[1] - pos[1], dz = p[2] - pos[2];
    if (dx * dx + dy * dy + dz * dz > NET_POS_THRESHOLD_M * NET_POS_THRESHOLD_M)
        return true;
    return net_rot_angle_between(r, rot) > NET_ORI_THRESHOLD_DEG * DYN_DEG;
}
