/* SPDX-License-Identifier: MIT
 * The state and what is read off it: the zero state, Euler angles in and out,
 * the rotation and H-matrices, heading, the current in body axes, energy and
 * the per-step hash. Below forces, constraints and integrators, which all use
 * it: this file calls nothing else in dynamics/. */
#include "dyn.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

dyn_state dyn_state_zero(void)
{
    dyn_state s;
    memset(&s, 0, sizeof s);
    s.quat[0] = 1;
    return s;
}

void dyn_state_set_euler(dyn_state *s, double phi, double theta, double psi)
{
    const double cr = cos(phi / 2), sr = sin(phi / 2);
    const double cp = cos(theta / 2), sp = sin(theta / 2);
    const double cy = cos(psi / 2), sy = sin(psi / 2);
    /* q = q_z(psi) q_y(theta) q_x(phi): the zyx convention. */
    s->quat[0] = cy * cp * cr + sy * sp * sr;
    s->quat[1] = cy * cp * sr - sy * sp * cr;
    s->quat[2] = cy * sp * cr + sy * cp * sr;
    s->quat[3] = sy * cp * cr - cy * sp * sr;
}

void dyn_state_rotation(const dyn_state *s, double R[3][3])
{
    const double w = s->quat[0], x = s->quat[1], y = s->quat[2], z = s->quat[3];
    R[0][0] = 1 - 2 * (y * y + z * z);
    R[0][1] = 2 * (x * y - w * z);
    R[0][2] = 2 * (x * z + w * y);
    R[1][0] = 2 * (x * y + w * z);
    R[1][1] = 1 - 2 * (x * x + z * z);
    R[1][2] = 2 * (y * z - w * x);
    R[2][0] = 2 * (x * z - w * y);
    R[2][1] = 2 * (y * z + w * x);
    R[2][2] = 1 - 2 * (x * x + y * y);
}

void dyn_state_euler(const dyn_state *s, double *phi, double *theta, double *psi)
{
    double R[3][3];
    dyn_state_rotation(s, R);
    /* theta from atan2 of the full vector, not asin: exact near +-90 deg. */
    const double horiz = sqrt(R[0][0] * R[0][0] + R[1][0] * R[1][0]);
    const double th = atan2(-R[2][0], horiz);
    double ph, ps;
    if (horiz > 1e-9) {
        ph = atan2(R[2][1], R[2][2]);
        ps = atan2(R[1][0], R[0][0]);
    } else {
        /* Nose straight up or down: roll and yaw are the same rotation.
         * Report it all as yaw (roll 0), from the body y axis's direction. */
        ph = 0;
        ps = atan2(-R[0][1], R[1][1]);
    }
    if (phi)
        *phi = ph;
    if (theta)
        *theta = th;
    if (psi)
        *psi = ps;
}

double dyn_heading(const dyn_state *s)
{
    double psi;
    dyn_state_euler(s, NULL, NULL, &psi);
    if (psi < 0)
        psi += 2 * DYN_PI;
    if (psi >= 2 * DYN_PI)
        psi -= 2 * DYN_PI;
    return psi;
}

double dyn_angle_unwrap(double prev, double psi)
{
    double d = psi - prev;
    d -= 2 * DYN_PI * floor((d + DYN_PI) / (2 * DYN_PI));
    return prev + d;
}

void dyn_state_hmatrix(const dyn_state *s, double H[16])
{
    double R[3][3];
    dyn_state_rotation(s, R);
    for (int c = 0; c < 3; c++)
        for (int r = 0; r < 3; r++)
            H[c * 4 + r] = R[r][c];
    H[3] = H[7] = H[11] = 0;
    H[12] = s->pos[0];
    H[13] = s->pos[1];
    H[14] = s->pos[2];
    H[15] = 1;
}

void dyn_current_body(const dyn_state *s, const dyn_env *env, double out[3])
{
    double R[3][3];
    dyn_state_rotation(s, R);
    for (int i = 0; i < 3; i++)
        out[i] = R[0][i] * env->current[0] + R[1][i] * env->current[1] +
                 R[2][i] * env->current[2];
}

double dyn_kinetic_energy(const double *M, const double nu[6])
{
    double e = 0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            e += nu[i] * M[i * 6 + j] * nu[j];
    return e / 2;
}

uint64_t dyn_state_hash(const dyn_state *s, uint64_t h)
{
    if (h == 0)
        h = 1469598103934665603ULL;
    const unsigned char *b = (const unsigned char *)s;
    for (size_t i = 0; i < sizeof *s; i++) {
        h ^= b[i];
        h *= 1099511628211ULL;
    }
    return h;
}
