/* SPDX-License-Identifier: MIT
 * Vehicle parameters: the name table, derived quantities (mass matrix and its
 * inverse) and run-time editing by name. */
#include "dyn.h"

#include <math.h>
#include <string.h>

static const struct {
    const char *name;
    dyn_param_kind kind;
    double def;
    const char *doc;
} param_table[DYN_PARAM_COUNT] = {
#define DYN_PARAM_ROW_(n, k, d, doc) {#n, k, d, doc},
    DYN_PARAM_LIST(DYN_PARAM_ROW_)
#undef DYN_PARAM_ROW_
};

const char *dyn_param_name(dyn_param_id id)
{
    return id >= 0 && id < DYN_PARAM_COUNT ? param_table[id].name : "?";
}

dyn_param_kind dyn_param_kind_of(dyn_param_id id) { return param_table[id].kind; }
double dyn_param_default(dyn_param_id id) { return param_table[id].def; }
const char *dyn_param_doc(dyn_param_id id) { return param_table[id].doc; }

dyn_param_id dyn_param_find(const char *name)
{
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        if (strcmp(param_table[i].name, name) == 0)
            return (dyn_param_id)i;
    return DYN_PARAM_COUNT;
}

/* Optimal string alignment distance (Levenshtein plus adjacent swaps), with
 * case differences costing half so that 'xpp' suggests 'Xpp'. Scaled by 2. */
static int edit_distance2(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 31 || lb > 31)
        return 1000;
    int d[33][33];
    for (size_t i = 0; i <= la; i++)
        d[i][0] = (int)(2 * i);
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = (int)(2 * j);
    for (size_t i = 1; i <= la; i++) {
        for (size_t j = 1; j <= lb; j++) {
            int sub = 2;
            if (a[i - 1] == b[j - 1])
                sub = 0;
            else if ((a[i - 1] | 32) == (b[j - 1] | 32))
                sub = 1;
            int best = d[i - 1][j - 1] + sub;
            if (d[i - 1][j] + 2 < best)
                best = d[i - 1][j] + 2;
            if (d[i][j - 1] + 2 < best)
                best = d[i][j - 1] + 2;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 2 < best)
                best = d[i - 2][j - 2] + 2;
            d[i][j] = best;
        }
    }
    return d[la][lb];
}

const char *dyn_param_suggest(const char *unknown)
{
    static const char *const extra[] = {"STATION_X", "STATION_H", "STATION_B", "VEHICLE_NAME"};
    const char *best = NULL;
    int best_d = 1000;
    for (int i = 0; i < DYN_PARAM_COUNT + 4; i++) {
        const char *cand = i < DYN_PARAM_COUNT ? param_table[i].name : extra[i - DYN_PARAM_COUNT];
        int d = edit_distance2(unknown, cand);
        if (d < best_d) {
            best_d = d;
            best = cand;
        }
    }
    /* At most two edits, and fewer than half the name's letters. */
    size_t len = strlen(unknown);
    if (best_d <= 4 && (size_t)best_d < len)
        return best;
    return NULL;
}

const char *dyn_axis_name(dyn_axis axis)
{
    static const char *const n[] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
    return axis >= 0 && axis < DYN_AXIS_COUNT ? n[axis] : "?";
}

const char *dyn_part_name(dyn_part part)
{
    static const char *const n[] = {"Newton-Euler", "angular-angular", "linear-angular",
                                    "linear-linear and control", "cross-flow drag",
                                    "hydrostatic", "constraints and contact"};
    return part >= 0 && part < DYN_PART_COUNT ? n[part] : "?";
}

const char *dyn_actuator_name(dyn_actuator act)
{
    static const char *const n[] = {"rudder", "stern", "bow_port", "bow_stbd", "rpm"};
    return act >= 0 && act < DYN_ACT_COUNT ? n[act] : "?";
}

/* M = M_RB + M_A (vehicle-model.md section 3). */
void dyn_rigid_body_matrix(const dyn_vehicle *v, double M[6][6])
{
    const double *P = v->p;
    double m = P[DYN_P_W] / P[DYN_P_g];
    double xg = P[DYN_P_xG], yg = P[DYN_P_yG], zg = P[DYN_P_zG];
    memset(M, 0, sizeof(double) * 36);
    M[0][0] = M[1][1] = M[2][2] = m;
    /* -m S(rG) in the upper right; S(a) b = a x b. */
    /* S(rG) = [0 -zg yg; zg 0 -xg; -yg xg 0] */
    M[0][4] = m * zg;
    M[0][5] = -m * yg;
    M[1][3] = -m * zg;
    M[1][5] = m * xg;
    M[2][3] = m * yg;
    M[2][4] = -m * xg;
    /* m S(rG) in the lower left. */
    M[3][1] = -m * zg;
    M[3][2] = m * yg;
    M[4][0] = m * zg;
    M[4][2] = -m * xg;
    M[5][0] = -m * yg;
    M[5][1] = m * xg;
    M[3][3] = P[DYN_P_Ix];
    M[4][4] = P[DYN_P_Iy];
    M[5][5] = P[DYN_P_Iz];
    M[3][4] = M[4][3] = -P[DYN_P_Ixy];
    M[3][5] = M[5][3] = -P[DYN_P_Ixz];
    M[4][5] = M[5][4] = -P[DYN_P_Iyz];
}

static void added_mass_matrix(const dyn_vehicle *v, double A[6][6])
{
    const double *P = v->p;
    double L = P[DYN_P_L], rho = P[DYN_P_rho];
    double r3 = rho * pow(L, 3) / 2, r4 = rho * pow(L, 4) / 2, r5 = rho * pow(L, 5) / 2;
    memset(A, 0, sizeof(double) * 36);
    A[0][0] = -r3 * P[DYN_P_Xudot];
    A[1][1] = -r3 * P[DYN_P_Yvdot];
    A[1][3] = -r4 * P[DYN_P_Ypdot];
    A[1][5] = -r4 * P[DYN_P_Yrdot];
    A[2][2] = -r3 * P[DYN_P_Zwdot];
    A[2][4] = -r4 * P[DYN_P_Zqdot];
    A[3][1] = -r4 * P[DYN_P_Kvdot];
    A[3][3] = -r5 * P[DYN_P_Kpdot];
    A[3][5] = -r5 * P[DYN_P_Krdot];
    A[4][2] = -r4 * P[DYN_P_Mwdot];
    A[4][4] = -r5 * P[DYN_P_Mqdot];
    A[5][1] = -r4 * P[DYN_P_Nvdot];
    A[5][3] = -r5 * P[DYN_P_Npdot];
    A[5][5] = -r5 * P[DYN_P_Nrdot];
}

static void set_err(dyn_error *err, const char *msg)
{
    if (err) {
        strncpy(err->msg, msg, sizeof err->msg - 1);
        err->msg[sizeof err->msg - 1] = '\0';
    }
}

/* Cholesky test: a symmetric matrix is positive definite iff every pivot of
 * its Cholesky factorisation is positive. */
static int positive_definite3(const double *I)
{
    double l11 = I[0];
    if (!(l11 > 0))
        return 0;
    double a = I[3] / sqrt(l11);
    double l22 = I[4] - a * a;
    if (!(l22 > 0))
        return 0;
    double b = I[6] / sqrt(l11);
    double c = (I[7] - a * b) / sqrt(l22);
    double l33 = I[8] - b * b - c * c;
    return l33 > 0;
}

static double norm1(const double *A)
{
    double best = 0;
    for (int j = 0; j < 6; j++) {
        double s = 0;
        for (int i = 0; i < 6; i++)
            s += fabs(A[i * 6 + j]);
        if (s > best)
            best = s;
    }
    return best;
}

_Static_assert(DYN_MAX_STATIONS % DYN_CF_LANES == 0,
               "the padded cross-flow arrays must fit DYN_MAX_STATIONS");

/* What the equations would otherwise recompute at every evaluation from
 * the vehicle file alone (dyn_forces.c reads these). */
static void derive_step_constants(dyn_vehicle *v)
{
    const double *P = v->p;
    const double W = P[DYN_P_W], B = P[DYN_P_B];
    v->hs_wb = W - B;
    v->hs_x = P[DYN_P_xG] * W - P[DYN_P_xB] * B;
    v->hs_y = P[DYN_P_yG] * W - P[DYN_P_yB] * B;
    v->hs_z = P[DYN_P_zG] * W - P[DYN_P_zB] * B;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            v->mass_inverse_t[j][i] = v->mass_inverse[i][j];

    /* Cross-flow: the trapezoid rule sum_k h_k (f_k-1 + f_k) / 2 is
     * sum_k w_k f_k with w_k half the length of the two intervals beside
     * station k; -rho/2 (the sign of Y, Z and N; M takes the opposite) is
     * folded into the weights. */
    const int n = v->station_count;
    const double half_rho = P[DYN_P_rho] / 2;
    v->cf_count = (n + DYN_CF_LANES - 1) / DYN_CF_LANES * DYN_CF_LANES;
    for (int k = 0; k < v->cf_count; k++) {
        if (k >= n) {
            v->cf_x[k] = v->cf_ch[k] = v->cf_cb[k] = v->cf_w[k] = v->cf_wx[k] = 0;
            continue;
        }
        const double x = v->station_x[k];
        const double left = k > 0 ? x - v->station_x[k - 1] : 0;
        const double right = k < n - 1 ? v->station_x[k + 1] - x : 0;
        v->cf_x[k] = x;
        v->cf_ch[k] = P[DYN_P_Cdy] * v->station_h[k];
        v->cf_cb[k] = P[DYN_P_Cdz] * v->station_b[k];
        v->cf_w[k] = -half_rho * ((left + right) / 2);
        v->cf_wx[k] = v->cf_w[k] * x;
    }
}

int dyn_vehicle_derive(dyn_vehicle *v, dyn_error *err)
{
    const double *P = v->p;
    char msg[256];
    for (int i = 0; i < DYN_PARAM_COUNT; i++) {
        if (!isfinite(P[i])) {
            snprintf(msg, sizeof msg, "%s is not a finite number", param_table[i].name);
            set_err(err, msg);
            return -1;
        }
    }
    static const dyn_param_id positive[] = {DYN_P_L,   DYN_P_g,       DYN_P_W,
                                            DYN_P_rho, DYN_P_RPM_MAX, DYN_P_RUDDER_MAX_DEG,
                                            DYN_P_STERN_MAX_DEG, DYN_P_BOW_MAX_DEG,
                                            DYN_P_T_FIN, DYN_P_T_RPM};
    for (size_t i = 0; i < sizeof positive / sizeof positive[0]; i++) {
        if (!(P[positive[i]] > 0)) {
            snprintf(msg, sizeof msg, "%s must be positive (got %g)", param_table[positive[i]].name,
                     P[positive[i]]);
            set_err(err, msg);
            return -1;
        }
    }
    if (P[DYN_P_B] < 0) {
        snprintf(msg, sizeof msg, "B (buoyancy) must not be negative (got %g)", P[DYN_P_B]);
        set_err(err, msg);
        return -1;
    }
    if (P[DYN_P_Cdy] < 0 || P[DYN_P_Cdz] < 0) {
        set_err(err, "Cdy and Cdz (cross-flow drag coefficients) must not be negative");
        return -1;
    }
    if (v->station_count < 2) {
        set_err(err, "the vehicle needs at least two hull stations (STATION_X)");
        return -1;
    }
    for (int k = 0; k < v->station_count; k++) {
        if (!isfinite(v->station_x[k]) || !isfinite(v->station_h[k]) ||
            !isfinite(v->station_b[k])) {
            snprintf(msg, sizeof msg, "station %d is not finite", k + 1);
            set_err(err, msg);
            return -1;
        }
        if (k > 0 && !(v->station_x[k] > v->station_x[k - 1])) {
            snprintf(msg, sizeof msg,
                     "STATION_X must increase strictly (station %d at %g after %g)", k + 1,
                     v->station_x[k], v->station_x[k - 1]);
            set_err(err, msg);
            return -1;
        }
        if (v->station_h[k] < 0 || v->station_b[k] < 0) {
            snprintf(msg, sizeof msg, "station %d has a negative height or breadth", k + 1);
            set_err(err, msg);
            return -1;
        }
    }
    double I[3][3] = {{P[DYN_P_Ix], -P[DYN_P_Ixy], -P[DYN_P_Ixz]},
                      {-P[DYN_P_Ixy], P[DYN_P_Iy], -P[DYN_P_Iyz]},
                      {-P[DYN_P_Ixz], -P[DYN_P_Iyz], P[DYN_P_Iz]}};
    if (!positive_definite3(&I[0][0])) {
        set_err(err, "the inertia matrix [Ix -Ixy -Ixz; -Ixy Iy -Iyz; -Ixz -Iyz Iz] is not "
                     "positive definite");
        return -1;
    }
    v->mass = P[DYN_P_W] / P[DYN_P_g];
    double A[6][6];
    dyn_rigid_body_matrix(v, v->mass_matrix);
    added_mass_matrix(v, A);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            v->mass_matrix[i][j] += A[i][j];
    if (dyn_mat_invert(6, &v->mass_matrix[0][0], &v->mass_inverse[0][0]) != 0) {
        set_err(err, "the mass matrix (rigid body plus added mass) is singular");
        return -1;
    }
    v->mass_cond = norm1(&v->mass_matrix[0][0]) * norm1(&v->mass_inverse[0][0]);
    if (!(v->mass_cond < 1e12)) {
        snprintf(msg, sizeof msg,
                 "the mass matrix is ill-conditioned (condition number %.3g): check the "
                 "added-mass coefficients",
                 v->mass_cond);
        set_err(err, msg);
        return -1;
    }
    /* A mass matrix whose diagonal is not positive accelerates the wrong way. */
    for (int i = 0; i < 6; i++) {
        if (!(v->mass_matrix[i][i] > 0)) {
            snprintf(msg, sizeof msg,
                     "mass matrix diagonal entry %d is not positive (%g): an added-mass "
                     "coefficient has the wrong sign",
                     i + 1, v->mass_matrix[i][i]);
            set_err(err, msg);
            return -1;
        }
    }
    double L = P[DYN_P_L], rho = P[DYN_P_rho];
    v->r2 = rho * L * L / 2;
    v->r3 = v->r2 * L;
    v->r4 = v->r3 * L;
    v->r5 = v->r4 * L;
    v->wake_ct1 = sqrt(0.008 * L * L / 2 + 1) - 1;
    derive_step_constants(v);
    const double deg = DYN_DEG;
    v->act_max[DYN_ACT_RUDDER] = P[DYN_P_RUDDER_MAX_DEG] * deg;
    v->act_max[DYN_ACT_STERN] = P[DYN_P_STERN_MAX_DEG] * deg;
    v->act_max[DYN_ACT_BOW_PORT] = P[DYN_P_BOW_MAX_DEG] * deg;
    v->act_max[DYN_ACT_BOW_STBD] = P[DYN_P_BOW_MAX_DEG] * deg;
    v->act_max[DYN_ACT_RPM] = P[DYN_P_RPM_MAX];
    for (int a = 0; a < DYN_ACT_RPM; a++)
        v->act_tau[a] = P[DYN_P_T_FIN];
    v->act_tau[DYN_ACT_RPM] = P[DYN_P_T_RPM];
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        v->act_rate[a] = 1 / v->act_tau[a];
    return 0;
}

int dyn_vehicle_set(dyn_vehicle *v, const char *name, double value, dyn_error *err)
{
    dyn_param_id id = dyn_param_find(name);
    char msg[200];
    if (id == DYN_PARAM_COUNT) {
        const char *s = dyn_param_suggest(name);
        if (s)
            snprintf(msg, sizeof msg, "unknown name '%s' (did you mean '%s'?)", name, s);
        else
            snprintf(msg, sizeof msg, "unknown name '%s'", name);
        set_err(err, msg);
        return -1;
    }
    if (!isfinite(value)) {
        snprintf(msg, sizeof msg, "%s: value is not a finite number", name);
        set_err(err, msg);
        return -1;
    }
    dyn_vehicle trial = *v;
    trial.p[id] = value;
    if (dyn_vehicle_derive(&trial, err) != 0)
        return -1;
    *v = trial;
    return 0;
}

int dyn_vehicle_load_or_default(const char *path, dyn_vehicle *out, dyn_error *err)
{
    if (path)
        return dyn_vehicle_load(path, out, NULL, err);
    size_t len = 0;
    const char *text = dyn_default_vehicle_text(&len);
    return dyn_vehicle_parse(text, len, DYN_DEFAULT_VEHICLE_NAME, out, NULL, err);
}
