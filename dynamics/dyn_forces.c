/* SPDX-License-Identifier: MIT
 * The six equations of motion of the NPS AUV, each in the thesis's six
 * parts. Every term follows shared/docs/vehicle-model.md section 3; each was
 * re-derived rather than copied (the rigid-body terms from the Newton-Euler
 * equations about the centre of buoyancy with the CG at rG; the hydrostatics
 * from -g(eta); the cross-flow moments from M = -x dZ, N = x dY), because the
 * thesis listing and other transcriptions carry sign errors.
 *
 * Determinism: every sum here is evaluated in a fixed source order, and
 * dyn_equation_eval() reads only its arguments, so the same inputs give the
 * same bits on whichever thread evaluates an equation. */
#include "dyn.h"
#include "dyn_constraints.h"

#include <math.h>
#include <string.h>

#define P(name) (v->p[DYN_P_##name])

static double sgn(double x) { return (x > 0) - (x < 0); }

static void cross_flow_all(const dyn_vehicle *v, const double nu[6], double out[4]);

static double clampd(double x, double lim)
{
    return x > lim ? lim : (x < -lim ? -lim : x);
}

void dyn_kin_prepare(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                     dyn_kin *k)
{
    memcpy(k->nu, s->nu, sizeof k->nu);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        k->act[a] = clampd(s->act[a], v->act_max[a]);

    /* sin/cos of roll and pitch from the quaternion, without the Euler
     * singularity: the body z axis in world coordinates is
     * R[2][*] = (-sin th, cos th sin ph, cos th cos ph). */
    const double w = s->quat[0], x = s->quat[1], y = s->quat[2], z = s->quat[3];
    double r20 = 2 * (x * z - w * y);
    double r21 = 2 * (y * z + w * x);
    double r22 = 1 - 2 * (x * x + y * y);
    k->sth = -r20;
    k->cth_sph = r21;
    k->cth_cph = r22;

    /* Propulsion (Healey & Lienard): advance ratio, thrust coefficient and
     * the wake factor eps that scales the propeller-wake terms. u is
     * guarded away from zero keeping its sign; the products that use these
     * all carry u^2 or u, so the guard does not show in the forces. */
    const double u = s->nu[0];
    const double n = k->act[DYN_ACT_RPM] * (2 * DYN_PI / 60);
    const double ug = fabs(u) > 1e-10 ? u : (u < 0 ? -1e-10 : 1e-10);
    const double eta = 0.012 * n / ug;
    const double L = P(L);
    k->xprop = P(Cd0) * (eta * fabs(eta) - 1);
    double ct = 0.008 * L * L * eta * fabs(eta) / 2;
    /* sqrt(Ct + 1) is real only for Ct >= -1 (hard astern at low speed);
     * the wake factor is taken at that limit beyond it. */
    if (ct < -1)
        ct = -1;
    const double su = ug > 0 ? 1.0 : -1.0;
    k->eps = -1 + sgn(n) / su * (sqrt(ct + 1) - 1) / v->wake_ct1;
    cross_flow_all(v, s->nu, k->cross_flow);
    k->u_lin = s->nu[0];
    dyn_constraints_prepare(v, s, env, k);
}

/* Trapezoid rule over the stations of the cross-flow integrands
 * f_Y = D a / U, f_Z = D b / U, x f_Z and x f_Y, in station order. */
static void cross_flow_all(const dyn_vehicle *v, const double nu[6], double out[4])
{
    const double vv = nu[1], w = nu[2], q = nu[4], r = nu[5];
    const double cdy = P(Cdy), cdz = P(Cdz);
    double sy = 0, sz = 0, sm = 0, sn = 0;
    double py = 0, pz = 0, pm = 0, pn = 0, xprev = 0;
    for (int i = 0; i < v->station_count; i++) {
        const double x = v->station_x[i];
        const double a = vv + x * r;
        const double b = w - x * q;
        const double U = sqrt(a * a + b * b);
        double fy = 0, fz = 0, fm = 0, fn = 0;
        if (U > 1e-12) {
            const double D = cdy * v->station_h[i] * a * a + cdz * v->station_b[i] * b * b;
            fy = D * a / U;
            fz = D * b / U;
            fm = x * D * b / U;
            fn = x * D * a / U;
        }
        if (i > 0) {
            const double h = x - xprev;
            sy += h * (fy + py) / 2;
            sz += h * (fz + pz) / 2;
            sm += h * (fm + pm) / 2;
            sn += h * (fn + pn) / 2;
        }
        py = fy;
        pz = fz;
        pm = fm;
        pn = fn;
        xprev = x;
    }
    const double half_rho = P(rho) / 2;
    out[0] = -half_rho * sy; /* Y */
    out[1] = -half_rho * sz; /* Z */
    out[2] = half_rho * sm;  /* M = -x dZ */
    out[3] = -half_rho * sn; /* N = x dY */
}

static double cross_flow(const dyn_vehicle *v, const dyn_kin *k, dyn_axis axis)
{
    (void)v;
    switch (axis) {
    case DYN_SWAY: return k->cross_flow[0];
    case DYN_HEAVE: return k->cross_flow[1];
    case DYN_PITCH: return k->cross_flow[2];
    case DYN_YAW: return k->cross_flow[3];
    default: return 0;
    }
}

/* Weight W along the world down axis d = (-sin th, cos th sin ph,
 * cos th cos ph) at the CG, plus the stations' buoyancy force and moment. */
static double hydrostatic_surface(const dyn_vehicle *v, const dyn_kin *k, dyn_axis axis)
{
    const double W = P(W), xG = P(xG), yG = P(yG), zG = P(zG);
    const double fx = -W * k->sth, fy = W * k->cth_sph, fz = W * k->cth_cph;
    switch (axis) {
    case DYN_SURGE: return fx + k->buoy_f[0];
    case DYN_SWAY: return fy + k->buoy_f[1];
    case DYN_HEAVE: return fz + k->buoy_f[2];
    case DYN_ROLL: return (yG * fz - zG * fy) + k->buoy_m[0];
    case DYN_PITCH: return (zG * fx - xG * fz) + k->buoy_m[1];
    case DYN_YAW: return (xG * fy - yG * fx) + k->buoy_m[2];
    default: return 0;
    }
}

void dyn_equation_eval(const dyn_vehicle *v, const dyn_kin *k, dyn_axis axis,
                       double out[DYN_PART_COUNT])
{
    const double u = k->nu[0], vv = k->nu[1], w = k->nu[2];
    const double p = k->nu[3], q = k->nu[4], r = k->nu[5];
    const double dr = k->act[DYN_ACT_RUDDER], ds = k->act[DYN_ACT_STERN];
    const double db = k->act[DYN_ACT_BOW_PORT] + k->act[DYN_ACT_BOW_STBD];
    const double m = v->mass, r2 = v->r2, r3 = v->r3, r4 = v->r4, r5 = v->r5;
    const double xG = P(xG), yG = P(yG), zG = P(zG);
    const double Ix = P(Ix), Iy = P(Iy), Iz = P(Iz), Ixy = P(Ixy), Iyz = P(Iyz), Ixz = P(Ixz);
    const double W = P(W), B = P(B);
    const double WB = W - B;
    const double sth = k->sth, cs = k->cth_sph, cc = k->cth_cph;
    const double eps = k->eps, uu = u * u;
    /* The speed that multiplies the hydrodynamic terms linear in u (u q,
     * u w, u v, u r, u p): u itself, except astern in bounded worlds
     * (k->u_lin, docs/constraints.md "Astern"). */
    const double ul = k->u_lin;

    switch (axis) {
    case DYN_SURGE:
        out[DYN_PART_NEWTON_EULER] =
            m * (vv * r - w * q + xG * (q * q + r * r) - yG * p * q - zG * p * r);
        out[DYN_PART_ANGULAR_ANGULAR] =
            r4 * (P(Xpp) * p * p + P(Xqq) * q * q + P(Xrr) * r * r + P(Xpr) * p * r);
        out[DYN_PART_LINEAR_ANGULAR] = r3 * (P(Xwq) * w * q + P(Xvp) * vv * p + P(Xvr) * vv * r);
        out[DYN_PART_LINEAR_LINEAR] =
            r2 * (P(Xvv) * vv * vv + P(Xww) * w * w) +
            r3 * (P(Xrdr) * ul * r * dr + (P(Xqds) * ds + P(Xqdb2) * db) * ul * q) +
            r2 * (P(Xvdr) * ul * vv * dr + (P(Xwds) * ds + P(Xwdb2) * db) * ul * w +
                  (P(Xdsds) * ds * ds + P(Xdrdr) * dr * dr) * uu) +
            eps * (r3 * P(Xqdsn) * ul * q * ds +
                   r2 * (P(Xwdsn) * ul * w * ds + P(Xdsdsn) * uu * ds * ds)) +
            r2 * uu * k->xprop;
        out[DYN_PART_CROSS_FLOW] = 0;
        out[DYN_PART_HYDROSTATIC] = -WB * sth;
        break;
    case DYN_SWAY:
        out[DYN_PART_NEWTON_EULER] =
            -m * (u * r - w * p + xG * p * q - yG * (p * p + r * r) + zG * q * r);
        out[DYN_PART_ANGULAR_ANGULAR] = r4 * (P(Ypq) * p * q + P(Yqr) * q * r);
        out[DYN_PART_LINEAR_ANGULAR] = r3 * (P(Yp) * ul * p + P(Yr) * ul * r + P(Yvq) * vv * q +
                                             P(Ywp) * w * p + P(Ywr) * w * r);
        out[DYN_PART_LINEAR_LINEAR] =
            r2 * (P(Yv) * ul * vv + P(Yvw) * vv * w) + r2 * P(Ydr) * uu * dr;
        out[DYN_PART_CROSS_FLOW] = cross_flow(v, k, DYN_SWAY);
        out[DYN_PART_HYDROSTATIC] = WB * cs;
        break;
    case DYN_HEAVE:
        out[DYN_PART_NEWTON_EULER] =
            -m * (vv * p - u * q + xG * p * r + yG * q * r - zG * (p * p + q * q));
        out[DYN_PART_ANGULAR_ANGULAR] =
            r4 * (P(Zpp) * p * p + P(Zpr) * p * r + P(Zrr) * r * r);
        out[DYN_PART_LINEAR_ANGULAR] = r3 * (P(Zq) * ul * q + P(Zvp) * vv * p + P(Zvr) * vv * r);
        out[DYN_PART_LINEAR_LINEAR] =
            r2 * (P(Zw) * ul * w + P(Zvv) * vv * vv) + r2 * uu * (P(Zds) * ds + P(Zdb2) * db) +
            eps * (r3 * P(Zqn) * ul * q + r2 * (P(Zwn) * ul * w + P(Zdsn) * uu * ds));
        out[DYN_PART_CROSS_FLOW] = cross_flow(v, k, DYN_HEAVE);
        out[DYN_PART_HYDROSTATIC] = WB * cc;
        break;
    case DYN_ROLL:
        out[DYN_PART_NEWTON_EULER] = (Iy - Iz) * q * r - Ixy * p * r + Iyz * (q * q - r * r) +
                                     Ixz * p * q -
                                     m * (yG * (vv * p - u * q) - zG * (u * r - w * p));
        out[DYN_PART_ANGULAR_ANGULAR] = r5 * (P(Kpq) * p * q + P(Kqr) * q * r);
        out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Kp) * ul * p + P(Kr) * ul * r + P(Kvq) * vv * q +
                                             P(Kwp) * w * p + P(Kwr) * w * r);
        out[DYN_PART_LINEAR_LINEAR] = r3 * (P(Kv) * ul * vv + P(Kvw) * vv * w) +
                                      eps * r4 * P(Kpn) * ul * p + r3 * P(Kprop) * uu * u +
                                      r3 * P(Kdb2) * uu * db;
        out[DYN_PART_CROSS_FLOW] = 0;
        out[DYN_PART_HYDROSTATIC] =
            (yG * W - P(yB) * B) * cc - (zG * W - P(zB) * B) * cs;
        break;
    case DYN_PITCH:
        out[DYN_PART_NEWTON_EULER] = (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q +
                                     Ixz * (r * r - p * p) +
                                     m * (xG * (vv * p - u * q) - zG * (w * q - vv * r));
        out[DYN_PART_ANGULAR_ANGULAR] =
            r5 * (P(Mpp) * p * p + P(Mpr) * p * r + P(Mrr) * r * r);
        out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Muq) * ul * q + P(Mvp) * vv * p + P(Mvr) * vv * r);
        out[DYN_PART_LINEAR_LINEAR] =
            r3 * (P(Muw) * ul * w + P(Mvv) * vv * vv) + r3 * uu * (P(Mds) * ds + P(Mdb2) * db) +
            eps * (r4 * P(Mqn) * ul * q + r3 * (P(Mwn) * ul * w + P(Mdsn) * uu * ds));
        out[DYN_PART_CROSS_FLOW] = cross_flow(v, k, DYN_PITCH);
        out[DYN_PART_HYDROSTATIC] =
            -(zG * W - P(zB) * B) * sth - (xG * W - P(xB) * B) * cc;
        break;
    case DYN_YAW:
        out[DYN_PART_NEWTON_EULER] = (Ix - Iy) * p * q + Ixy * (p * p - q * q) + Iyz * p * r -
                                     Ixz * q * r -
                                     m * (xG * (u * r - w * p) - yG * (w * q - vv * r));
        out[DYN_PART_ANGULAR_ANGULAR] = r5 * (P(Npq) * p * q + P(Nqr) * q * r);
        out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Np) * ul * p + P(Nr) * ul * r + P(Nvq) * vv * q +
                                             P(Nwp) * w * p + P(Nwr) * w * r);
        out[DYN_PART_LINEAR_LINEAR] =
            r3 * (P(Nv) * ul * vv + P(Nvw) * vv * w) + r3 * uu * (P(Ndr) * dr + P(Nprop));
        out[DYN_PART_CROSS_FLOW] = cross_flow(v, k, DYN_YAW);
        out[DYN_PART_HYDROSTATIC] =
            (xG * W - P(xB) * B) * cs + (yG * W - P(yB) * B) * sth;
        break;
    default:
        for (int i = 0; i < DYN_PART_COUNT; i++)
            out[i] = 0;
        return;
    }
    /* Near the free surface the buoyancy comes from the submerged part of
     * each station (dyn_constraints.c): weight at the CG plus that. Fully
     * submerged, the textbook terms above are used unchanged (bit for bit). */
    if (k->surface_active)
        out[DYN_PART_HYDROSTATIC] = hydrostatic_surface(v, k, axis);
    out[DYN_PART_CONSTRAINT] = axis < 3 ? k->contact_f[axis] : k->contact_m[axis - 3];
}

void dyn_forces_finish(const dyn_vehicle *v, dyn_forces *f)
{
    for (int a = 0; a < DYN_AXIS_COUNT; a++) {
        double t = 0;
        for (int p = 0; p < DYN_PART_COUNT; p++)
            t += f->part[a][p];
        f->tau[a] = t;
    }
    for (int i = 0; i < 6; i++) {
        double acc = 0;
        for (int j = 0; j < 6; j++)
            acc += v->mass_inverse[i][j] * f->tau[j];
        f->nu_dot[i] = acc;
    }
}

void dyn_forces_eval(const dyn_vehicle *v, const dyn_state *s, dyn_forces *f)
{
    dyn_kin k;
    dyn_kin_prepare(v, s, NULL, &k);
    for (int a = 0; a < DYN_AXIS_COUNT; a++)
        dyn_equation_eval(v, &k, (dyn_axis)a, f->part[a]);
    dyn_forces_finish(v, f);
    f->contacts = k.contacts;
}
