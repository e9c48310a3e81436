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
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define P(name) (v->p[DYN_P_##name])

static double sgn(double x) { return (x > 0) - (x < 0); }

static void cross_flow_all(const dyn_vehicle *v, const double nu[6], double out[4]);

/* The cross-flow speed below which the integrand is taken as 0 (m/s). */
#define CF_U_MIN 1e-12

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
    /* sgn(n) su is sgn(n) / su exactly (su is +-1), without the division. */
    k->eps = -1 + sgn(n) * su * (sqrt(ct + 1) - 1) / v->wake_ct1;
    cross_flow_all(v, s->nu, k->cross_flow);
    k->u_lin = s->nu[0];
    dyn_constraints_prepare(v, s, env, k);
}

/* The cross-flow integrals over the stations: at station k the lateral
 * and vertical flows a = v + x r and b = w - x q, U = |(a, b)|, the drag
 * D = Cdy H a^2 + Cdz B b^2 and the integrands D a / U, D b / U, x D b / U,
 * x D a / U, summed with the trapezoid weights of dyn_vehicle_derive().
 * One division and one square root per station and no branch: the U -> 0
 * guard is a select (there D ~ U^2, so D / max(U, 1e-12) goes to 0 with U).
 * The stations run in DYN_CF_LANES (2) lanes, each with its own partial
 * sums, and the lanes are added last, lane 0 first. The SSE2 path does
 * exactly the scalar path's operations two stations at a time, so both give
 * the same bits (IEEE add, multiply, divide and sqrt are exact to the
 * rounding; maxpd is the scalar path's select, NaN included). */
#if defined(__SSE2__)
static void cross_flow_all(const dyn_vehicle *v, const double nu[6], double out[4])
{
    const __m128d vv = _mm_set1_pd(nu[1]), w = _mm_set1_pd(nu[2]);
    const __m128d q = _mm_set1_pd(nu[4]), r = _mm_set1_pd(nu[5]);
    const __m128d tiny = _mm_set1_pd(CF_U_MIN);
    __m128d sy = _mm_setzero_pd(), sz = sy, sm = sy, sn = sy;
    for (int i = 0; i < v->cf_count; i += 2) {
        const __m128d x = _mm_loadu_pd(v->cf_x + i);
        const __m128d a = _mm_add_pd(vv, _mm_mul_pd(x, r));
        const __m128d b = _mm_sub_pd(w, _mm_mul_pd(x, q));
        const __m128d aa = _mm_mul_pd(a, a), bb = _mm_mul_pd(b, b);
        const __m128d U = _mm_sqrt_pd(_mm_add_pd(aa, bb));
        const __m128d D = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(v->cf_ch + i), aa),
                                     _mm_mul_pd(_mm_loadu_pd(v->cf_cb + i), bb));
        const __m128d g = _mm_div_pd(D, _mm_max_pd(U, tiny));
        const __m128d ga = _mm_mul_pd(g, a), gb = _mm_mul_pd(g, b);
        const __m128d cw = _mm_loadu_pd(v->cf_w + i), cwx = _mm_loadu_pd(v->cf_wx + i);
        sy = _mm_add_pd(sy, _mm_mul_pd(cw, ga));
        sz = _mm_add_pd(sz, _mm_mul_pd(cw, gb));
        sm = _mm_add_pd(sm, _mm_mul_pd(cwx, gb));
        sn = _mm_add_pd(sn, _mm_mul_pd(cwx, ga));
    }
    double l[4][2];
    _mm_storeu_pd(l[0], sy);
    _mm_storeu_pd(l[1], sz);
    _mm_storeu_pd(l[2], sm);
    _mm_storeu_pd(l[3], sn);
    out[0] = l[0][0] + l[0][1];    /* Y */
    out[1] = l[1][0] + l[1][1];    /* Z */
    out[2] = -(l[2][0] + l[2][1]); /* M = -x dZ */
    out[3] = l[3][0] + l[3][1];    /* N = x dY */
}
#else
static void cross_flow_all(const dyn_vehicle *v, const double nu[6], double out[4])
{
    const double vv = nu[1], w = nu[2], q = nu[4], r = nu[5];
    double sy[2] = {0, 0}, sz[2] = {0, 0}, sm[2] = {0, 0}, sn[2] = {0, 0};
    for (int i = 0; i < v->cf_count; i += 2) {
        for (int j = 0; j < 2; j++) {
            const double x = v->cf_x[i + j];
            const double a = vv + x * r;
            const double b = w - x * q;
            const double aa = a * a, bb = b * b;
            const double U = sqrt(aa + bb);
            const double D = v->cf_ch[i + j] * aa + v->cf_cb[i + j] * bb;
            const double g = D / (U > CF_U_MIN ? U : CF_U_MIN);
            const double ga = g * a, gb = g * b;
            sy[j] += v->cf_w[i + j] * ga;
            sz[j] += v->cf_w[i + j] * gb;
            sm[j] += v->cf_wx[i + j] * gb;
            sn[j] += v->cf_wx[i + j] * ga;
        }
    }
    out[0] = sy[0] + sy[1];    /* Y */
    out[1] = sz[0] + sz[1];    /* Z */
    out[2] = -(sm[0] + sm[1]); /* M = -x dZ */
    out[3] = sn[0] + sn[1];    /* N = x dY */
}
#endif
_Static_assert(DYN_CF_LANES == 2, "cross_flow_all runs two lanes");

/* What every equation reads, loaded once per evaluation. */
typedef struct eq_in {
    double u, vv, w, p, q, r; /* nu */
    double dr, ds, db;        /* rudder, stern, the bow pair's sum */
    double uu, ul;            /* u^2; the speed of the terms linear in u */
    double eps, xprop;        /* propeller wake factor, propulsion coefficient */
    double sth, cs, cc;       /* the world down axis in body axes */
} eq_in;

static void eq_in_load(const dyn_kin *k, eq_in *e)
{
    e->u = k->nu[0];
    e->vv = k->nu[1];
    e->w = k->nu[2];
    e->p = k->nu[3];
    e->q = k->nu[4];
    e->r = k->nu[5];
    e->dr = k->act[DYN_ACT_RUDDER];
    e->ds = k->act[DYN_ACT_STERN];
    e->db = k->act[DYN_ACT_BOW_PORT] + k->act[DYN_ACT_BOW_STBD];
    e->uu = e->u * e->u;
    /* The speed that multiplies the hydrodynamic terms linear in u (u q,
     * u w, u v, u r, u p): u itself, except astern in bounded worlds
     * (k->u_lin, docs/constraints.md "Astern"). */
    e->ul = k->u_lin;
    e->eps = k->eps;
    e->xprop = k->xprop;
    e->sth = k->sth;
    e->cs = k->cth_sph;
    e->cc = k->cth_cph;
}

/* The four hydrodynamic parts and the Newton-Euler part of each equation,
 * one function each, shared by dyn_equation_eval() and dyn_equations_all()
 * so that both give the same bits; finish_parts() adds the cross-flow,
 * hydrostatic and constraint parts. */
static void eq_surge(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double dr = e->dr, ds = e->ds, db = e->db, uu = e->uu, ul = e->ul;
    const double m = v->mass, r2 = v->r2, r3 = v->r3, r4 = v->r4;
    const double xG = P(xG), yG = P(yG), zG = P(zG);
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
        e->eps * (r3 * P(Xqdsn) * ul * q * ds +
                  r2 * (P(Xwdsn) * ul * w * ds + P(Xdsdsn) * uu * ds * ds)) +
        r2 * uu * e->xprop;
}

static void eq_sway(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double u = e->u, vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double dr = e->dr, uu = e->uu, ul = e->ul;
    const double m = v->mass, r2 = v->r2, r3 = v->r3, r4 = v->r4;
    const double xG = P(xG), yG = P(yG), zG = P(zG);
    out[DYN_PART_NEWTON_EULER] =
        -m * (u * r - w * p + xG * p * q - yG * (p * p + r * r) + zG * q * r);
    out[DYN_PART_ANGULAR_ANGULAR] = r4 * (P(Ypq) * p * q + P(Yqr) * q * r);
    out[DYN_PART_LINEAR_ANGULAR] = r3 * (P(Yp) * ul * p + P(Yr) * ul * r + P(Yvq) * vv * q +
                                         P(Ywp) * w * p + P(Ywr) * w * r);
    out[DYN_PART_LINEAR_LINEAR] =
        r2 * (P(Yv) * ul * vv + P(Yvw) * vv * w) + r2 * P(Ydr) * uu * dr;
}

static void eq_heave(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double u = e->u, vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double ds = e->ds, db = e->db, uu = e->uu, ul = e->ul;
    const double m = v->mass, r2 = v->r2, r3 = v->r3, r4 = v->r4;
    const double xG = P(xG), yG = P(yG), zG = P(zG);
    out[DYN_PART_NEWTON_EULER] =
        -m * (vv * p - u * q + xG * p * r + yG * q * r - zG * (p * p + q * q));
    out[DYN_PART_ANGULAR_ANGULAR] = r4 * (P(Zpp) * p * p + P(Zpr) * p * r + P(Zrr) * r * r);
    out[DYN_PART_LINEAR_ANGULAR] = r3 * (P(Zq) * ul * q + P(Zvp) * vv * p + P(Zvr) * vv * r);
    out[DYN_PART_LINEAR_LINEAR] =
        r2 * (P(Zw) * ul * w + P(Zvv) * vv * vv) + r2 * uu * (P(Zds) * ds + P(Zdb2) * db) +
        e->eps * (r3 * P(Zqn) * ul * q + r2 * (P(Zwn) * ul * w + P(Zdsn) * uu * ds));
}

static void eq_roll(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double u = e->u, vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double db = e->db, uu = e->uu, ul = e->ul;
    const double m = v->mass, r3 = v->r3, r4 = v->r4, r5 = v->r5;
    const double yG = P(yG), zG = P(zG);
    const double Iy = P(Iy), Iz = P(Iz), Ixy = P(Ixy), Iyz = P(Iyz), Ixz = P(Ixz);
    out[DYN_PART_NEWTON_EULER] = (Iy - Iz) * q * r - Ixy * p * r + Iyz * (q * q - r * r) +
                                 Ixz * p * q - m * (yG * (vv * p - u * q) - zG * (u * r - w * p));
    out[DYN_PART_ANGULAR_ANGULAR] = r5 * (P(Kpq) * p * q + P(Kqr) * q * r);
    out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Kp) * ul * p + P(Kr) * ul * r + P(Kvq) * vv * q +
                                         P(Kwp) * w * p + P(Kwr) * w * r);
    out[DYN_PART_LINEAR_LINEAR] = r3 * (P(Kv) * ul * vv + P(Kvw) * vv * w) +
                                  e->eps * r4 * P(Kpn) * ul * p + r3 * P(Kprop) * uu * u +
                                  r3 * P(Kdb2) * uu * db;
}

static void eq_pitch(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double u = e->u, vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double ds = e->ds, db = e->db, uu = e->uu, ul = e->ul;
    const double m = v->mass, r3 = v->r3, r4 = v->r4, r5 = v->r5;
    const double xG = P(xG), zG = P(zG);
    const double Ix = P(Ix), Iz = P(Iz), Ixy = P(Ixy), Iyz = P(Iyz), Ixz = P(Ixz);
    out[DYN_PART_NEWTON_EULER] = (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q +
                                 Ixz * (r * r - p * p) +
                                 m * (xG * (vv * p - u * q) - zG * (w * q - vv * r));
    out[DYN_PART_ANGULAR_ANGULAR] = r5 * (P(Mpp) * p * p + P(Mpr) * p * r + P(Mrr) * r * r);
    out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Muq) * ul * q + P(Mvp) * vv * p + P(Mvr) * vv * r);
    out[DYN_PART_LINEAR_LINEAR] =
        r3 * (P(Muw) * ul * w + P(Mvv) * vv * vv) + r3 * uu * (P(Mds) * ds + P(Mdb2) * db) +
        e->eps * (r4 * P(Mqn) * ul * q + r3 * (P(Mwn) * ul * w + P(Mdsn) * uu * ds));
}

static void eq_yaw(const dyn_vehicle *v, const eq_in *e, double *out)
{
    const double u = e->u, vv = e->vv, w = e->w, p = e->p, q = e->q, r = e->r;
    const double dr = e->dr, uu = e->uu, ul = e->ul;
    const double m = v->mass, r3 = v->r3, r4 = v->r4, r5 = v->r5;
    const double xG = P(xG), yG = P(yG);
    const double Ix = P(Ix), Iy = P(Iy), Ixy = P(Ixy), Iyz = P(Iyz), Ixz = P(Ixz);
    out[DYN_PART_NEWTON_EULER] = (Ix - Iy) * p * q + Ixy * (p * p - q * q) + Iyz * p * r -
                                 Ixz * q * r - m * (xG * (u * r - w * p) - yG * (w * q - vv * r));
    out[DYN_PART_ANGULAR_ANGULAR] = r5 * (P(Npq) * p * q + P(Nqr) * q * r);
    out[DYN_PART_LINEAR_ANGULAR] = r4 * (P(Np) * ul * p + P(Nr) * ul * r + P(Nvq) * vv * q +
                                         P(Nwp) * w * p + P(Nwr) * w * r);
    out[DYN_PART_LINEAR_LINEAR] =
        r3 * (P(Nv) * ul * vv + P(Nvw) * vv * w) + r3 * uu * (P(Ndr) * dr + P(Nprop));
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

/* The hydrostatic part of all six equations: fully submerged, weight and
 * buoyancy at their centres along the world down axis (the moment arms
 * from dyn_vehicle_derive); near the free surface, weight at the CG plus
 * the buoyancy of the submerged part of each station (dyn_constraints.c).
 * Fully submerged, the textbook terms are used unchanged (bit for bit). */
static void hydrostatics(const dyn_vehicle *v, const dyn_kin *k, const eq_in *e, double h[6])
{
    if (k->surface_active) {
        for (int a = 0; a < DYN_AXIS_COUNT; a++)
            h[a] = hydrostatic_surface(v, k, (dyn_axis)a);
        return;
    }
    h[DYN_SURGE] = -v->hs_wb * e->sth;
    h[DYN_SWAY] = v->hs_wb * e->cs;
    h[DYN_HEAVE] = v->hs_wb * e->cc;
    h[DYN_ROLL] = v->hs_y * e->cc - v->hs_z * e->cs;
    h[DYN_PITCH] = -v->hs_z * e->sth - v->hs_x * e->cc;
    h[DYN_YAW] = v->hs_x * e->cs + v->hs_y * e->sth;
}

/* The parts that come from dyn_kin_prepare's sums and the world: the
 * cross-flow integrals (none in surge and roll), the hydrostatics and the
 * contacts. */
static void finish_parts(const dyn_kin *k, const double hydro[6], dyn_axis axis, double *out)
{
    static const int cf_index[DYN_AXIS_COUNT] = {-1, 0, 1, -1, 2, 3};
    out[DYN_PART_CROSS_FLOW] = cf_index[axis] < 0 ? 0 : k->cross_flow[cf_index[axis]];
    out[DYN_PART_HYDROSTATIC] = hydro[axis];
    out[DYN_PART_CONSTRAINT] = axis < 3 ? k->contact_f[axis] : k->contact_m[axis - 3];
}

typedef void eq_fn(const dyn_vehicle *v, const eq_in *e, double *out);
static eq_fn *const equations[DYN_AXIS_COUNT] = {eq_surge, eq_sway,  eq_heave,
                                                 eq_roll,  eq_pitch, eq_yaw};

void dyn_equation_eval(const dyn_vehicle *v, const dyn_kin *k, dyn_axis axis,
                       double out[DYN_PART_COUNT])
{
    if (axis < 0 || axis >= DYN_AXIS_COUNT) {
        for (int i = 0; i < DYN_PART_COUNT; i++)
            out[i] = 0;
        return;
    }
    eq_in e;
    eq_in_load(k, &e);
    equations[axis](v, &e, out);
    double hydro[6];
    hydrostatics(v, k, &e, hydro);
    finish_parts(k, hydro, axis, out);
}

void dyn_equations_all(const dyn_vehicle *v, const dyn_kin *k,
                       double parts[DYN_AXIS_COUNT][DYN_PART_COUNT])
{
    eq_in e;
    eq_in_load(k, &e);
    eq_surge(v, &e, parts[DYN_SURGE]);
    eq_sway(v, &e, parts[DYN_SWAY]);
    eq_heave(v, &e, parts[DYN_HEAVE]);
    eq_roll(v, &e, parts[DYN_ROLL]);
    eq_pitch(v, &e, parts[DYN_PITCH]);
    eq_yaw(v, &e, parts[DYN_YAW]);
    double hydro[6];
    hydrostatics(v, k, &e, hydro);
    for (int a = 0; a < DYN_AXIS_COUNT; a++)
        finish_parts(k, hydro, (dyn_axis)a, parts[a]);
}

void dyn_forces_finish(const dyn_vehicle *v, dyn_forces *f)
{
    for (int a = 0; a < DYN_AXIS_COUNT; a++) {
        double t = 0;
        for (int p = 0; p < DYN_PART_COUNT; p++)
            t += f->part[a][p];
        f->tau[a] = t;
    }
    /* nu_dot_i = sum_j M^-1_ij tau_j, j in order for every i: down the
     * columns of M^-1 (the transposed copy), all six rows at once. */
    double acc[6] = {0, 0, 0, 0, 0, 0};
    for (int j = 0; j < 6; j++)
        for (int i = 0; i < 6; i++)
            acc[i] += v->mass_inverse_t[j][i] * f->tau[j];
    memcpy(f->nu_dot, acc, sizeof acc);
}

void dyn_forces_eval(const dyn_vehicle *v, const dyn_state *s, dyn_forces *f)
{
    dyn_kin k;
    dyn_kin_prepare(v, s, NULL, &k);
    dyn_equations_all(v, &k, f->part);
    dyn_forces_finish(v, f);
    f->contacts = k.contacts;
}
