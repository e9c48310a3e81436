/* SPDX-License-Identifier: MIT
 * The navigation filters of issue 12 (docs/autonomy.md, "Navigation
 * filters"):
 *   - dvl: an extended Kalman filter on X = (x, y, current north, current
 *     east, compass bias). It dead-reckons on the DVL's velocity over the
 *     ground while the DVL has bottom lock, and on its velocity through the
 *     water plus the estimated current when it has not; with bottom lock
 *     the difference of the two tracks measures the current; GPS fixes at
 *     the surface correct the position (and, through the turns, the bias).
 *   - tan: the same filter with terrain-aided fixes: a particle filter over
 *     (x, y, compass bias) moved by the DVL's displacement and weighted by
 *     the altimeter's and the four DVL beams' ranges against the chart (the
 *     world's floor), every tan_interval seconds; its mean and covariance
 *     replace the Kalman filter's position. Ranges that no particle
 *     explains are gated out, and a cloud that has lost the vehicle is
 *     detected and spread again (tan_consistent).
 * Deterministic: every draw comes from the navigator's own seeded stream. */
#include "gnc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NX 5
#define POS_Q_FLOOR 1e-4 /* m^2/s: the 10 Hz sampling of the motion, with exact sensors */

#define TAN_WINDOW 10 /* updates in the sequential test */

typedef struct gnc_tan {
    int n;
    double *x, *y, *b, *w; /* particles: position, compass bias, weight */
    double *tmp;           /* resampling scratch, 3 n */
    gnc_rng rng;
    double disp[2];        /* the measured-frame displacement since the last update, m */
    double water_s;        /* seconds of it flown on water track (the current added) */
    double cur_disp[2];    /* the current's displacement over those seconds, m */
    double q_acc;          /* position process variance accumulated, m^2 */
    double t_next;         /* the next terrain update, s */
    double interval, map_sigma;
    double alpha;          /* the share of the last update's information taken (tempering) */
    /* Divergence ("Divergence" in docs/autonomy.md): consecutive updates
     * whose ranges even the best particle cannot explain, the updates left
     * before detection is armed again after a re-spread, the re-spread's
     * 1-sigma (0: none in force) and the next one's. */
    int bad_run, hold;
    double spread, next_spread;
    int good_run;
    double win[TAN_WINDOW]; /* the best particle's normalised residual, the last updates */
    int win_k[TAN_WINDOW];  /* and their ranges */
    int win_n;              /* updates in win (its ring position is win_n % TAN_WINDOW) */
} gnc_tan;

#define TAN_BAD_RUN 5     /* inconsistent updates in a row that make a divergence */
#define TAN_HOLD 20       /* updates after a re-spread before detection is armed again */
#define TAN_SPREAD_MIN 25 /* m: the smallest re-spread 1-sigma */
#define TAN_SPREAD_MAX 400 /* m: the largest (the search's doubling stops there) */

void gnc_nav_config_defaults(gnc_nav_config *c)
{
    c->current_sigma = 0.5;
    c->current_walk = 0.002;
    c->init_sigma = 2.0;
    c->particles = 200;
    c->tan_interval = 3.0;
    c->map_sigma = 1.0;
    c->init_offset[0] = c->init_offset[1] = 0;
}

static double sq(double x) { return x * x; }

int gnc_nav_filter_init(gnc_nav *n, const gnc_nav_config *c, const gnc_sensor_config *sens,
                        uint64_t seed, int vehicle)
{
    gnc_nav_free(n);
    n->sens = sens;
    memset(n->X, 0, sizeof n->X);
    memset(n->P, 0, sizeof n->P);
    n->X[0] = n->start[0];
    n->X[1] = n->start[1];
    n->X[2] = n->current[0];
    n->X[3] = n->current[1];
    const double s0 = sens->perfect ? 0.0 : c->init_sigma;
    n->P[0][0] = n->P[1][1] = sq(s0) + 1e-6;
    /* The vehicle does not know exactly where it starts: the estimate
     * begins init_sigma off the mission's start, drawn from the run's seed. */
    gnc_rng start;
    gnc_rng_seed(&start, seed, (uint64_t)vehicle * 64u + 41u);
    n->X[0] += s0 * gnc_rng_normal(&start);
    n->X[1] += s0 * gnc_rng_normal(&start);
    n->X[0] += c->init_offset[0]; /* a bad initial fix (init_dx, init_dy): not in P */
    n->X[1] += c->init_offset[1];
    n->tan_divergences = n->tan_recoveries = 0;
    n->tan_event = 0;
    n->pos[0] = n->X[0];
    n->pos[1] = n->X[1];
    n->P[2][2] = n->P[3][3] = sq(c->current_sigma);
    const double sb = sens->perfect ? 0.0 : sens->m[GNC_SENSOR_COMPASS].bias;
    n->P[4][4] = sq(sb) + 1e-12;
    n->q_current = sq(c->current_walk);
    n->sigma_xy[0] = n->sigma_xy[1] = sqrt(n->P[0][0]);
    n->t_last = -1;
    if (n->mode != GNC_NAV_TAN)
        return 0;
    gnc_tan *t = calloc(1, sizeof *t);
    if (!t)
        return -1;
    t->n = c->particles;
    t->x = malloc((size_t)t->n * 7 * sizeof(double));
    if (!t->x) {
        free(t);
        return -1;
    }
    t->y = t->x + t->n;
    t->b = t->y + t->n;
    t->w = t->b + t->n;
    t->tmp = t->w + t->n;
    t->interval = c->tan_interval;
    t->map_sigma = c->map_sigma;
    gnc_rng_seed(&t->rng, seed, (uint64_t)vehicle * 64u + 40u);
    for (int i = 0; i < t->n; i++) {
        t->x[i] = n->X[0] + sqrt(n->P[0][0]) * gnc_rng_normal(&t->rng);
        t->y[i] = n->X[1] + sqrt(n->P[1][1]) * gnc_rng_normal(&t->rng);
        t->b[i] = sqrt(n->P[4][4]) * gnc_rng_normal(&t->rng);
        t->w[i] = 1.0 / t->n;
    }
    t->t_next = c->tan_interval;
    n->tan = t;
    return 0;
}

int gnc_nav_particles(const gnc_nav *n, const double **x, const double **y, const double **w)
{
    if (!n->tan) {
        *x = *y = *w = NULL;
        return 0;
    }
    *x = n->tan->x;
    *y = n->tan->y;
    *w = n->tan->w;
    return n->tan->n;
}

void gnc_nav_free(gnc_nav *n)
{
    if (n->tan) {
        free(n->tan->x);
        free(n->tan);
        n->tan = NULL;
    }
}

/* ------------------------------------------------------------------------
 * The Kalman filter
 * ---------------------------------------------------------------------- */

/* P = F P F' + Q for F = I + the entries (0,2) (1,3) (0,4) (1,4). */
static void predict_cov(double P[NX][NX], double F[NX][NX], const double Q[NX])
{
    double FP[NX][NX], N[NX][NX];
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += F[i][k] * P[k][j];
            FP[i][j] = s;
        }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += FP[i][k] * F[j][k];
            N[i][j] = s;
        }
    for (int i = 0; i < NX; i++)
        N[i][i] += Q[i];
    memcpy(P, N, sizeof N);
}

/* A two-component measurement z = H X + noise (covariance r I): the Kalman
 * update in Joseph form. Returns the normalised innovation squared. */
static double update2(gnc_nav *n, double H[2][NX], const double innov[2], double r)
{
    double PH[NX][2], S[2][2];
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < 2; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += n->P[i][k] * H[j][k];
            PH[i][j] = s;
        }
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += H[i][k] * PH[k][j];
            S[i][j] = s + (i == j ? r : 0);
        }
    const double det = S[0][0] * S[1][1] - S[0][1] * S[1][0];
    if (!(det > 0))
        return 0;
    const double Si[2][2] = {{S[1][1] / det, -S[0][1] / det}, {-S[1][0] / det, S[0][0] / det}};
    double K[NX][2];
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < 2; j++)
            K[i][j] = PH[i][0] * Si[0][j] + PH[i][1] * Si[1][j];
    for (int i = 0; i < NX; i++)
        n->X[i] += K[i][0] * innov[0] + K[i][1] * innov[1];
    /* Joseph: P = (I - K H) P (I - K H)' + K r K' */
    double A[NX][NX], AP[NX][NX], N[NX][NX];
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++)
            A[i][j] = (i == j) - (K[i][0] * H[0][j] + K[i][1] * H[1][j]);
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += A[i][k] * n->P[k][j];
            AP[i][j] = s;
        }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0;
            for (int k = 0; k < NX; k++)
                s += AP[i][k] * A[j][k];
            N[i][j] = s + r * (K[i][0] * K[j][0] + K[i][1] * K[j][1]);
        }
    memcpy(n->P, N, sizeof N);
    return innov[0] * (Si[0][0] * innov[0] + Si[0][1] * innov[1]) +
           innov[1] * (Si[1][0] * innov[0] + Si[1][1] * innov[1]);
}

/* Horizontal world velocity of body vector v through the measured attitude. */
static void world_h(const gnc_meas *m, const double v[3], double w[2])
{
    for (int i = 0; i < 2; i++)
        w[i] = m->R[i][0] * v[0] + m->R[i][1] * v[1] + m->R[i][2] * v[2];
}

/* The position's process noise per second: the DVL's white noise averaged
 * over its samples, the compass's white noise times the speed. */
static double pos_q_rate(const gnc_nav *n, double speed, int lock)
{
    const gnc_sensor_config *c = n->sens;
    if (c->perfect)
        return POS_Q_FLOOR;
    const gnc_noise_model *d = &c->m[GNC_SENSOR_DVL], *k = &c->m[GNC_SENSOR_COMPASS];
    const double fd = d->rate > 0 ? d->rate : 1, fk = k->rate > 0 ? k->rate : 1;
    const double sv = lock ? sq(d->white) + sq(d->scale * speed) : sq(d->water);
    return POS_Q_FLOOR + sv / fd + sq(speed * k->white) / fk;
}

static void tan_update(gnc_nav *n, const gnc_meas *m, const dyn_env *env);

static void report_sigma(gnc_nav *n)
{
    n->pos[0] = n->X[0];
    n->pos[1] = n->X[1];
    n->sigma_xy[0] = sqrt(n->P[0][0] > 0 ? n->P[0][0] : 0);
    n->sigma_xy[1] = sqrt(n->P[1][1] > 0 ? n->P[1][1] : 0);
    n->var_xy = 0.5 * (n->P[0][0] + n->P[1][1]);
    n->current[0] = n->X[2];
    n->current[1] = n->X[3];
}

void gnc_nav_filter_update(gnc_nav *n, const gnc_meas *m, const dyn_env *env)
{
    const double h = n->t_last >= 0 ? m->t - n->t_last : 0.0;
    n->t_last = m->t;
    n->pos[2] = m->depth;
    const int lock = m->dvl_bottom;
    double w[2];
    world_h(m, lock ? m->dvl_ground : m->dvl_water, w);
    const double cb = cos(n->X[4]), sb = sin(n->X[4]);
    const double vx = cb * w[0] + sb * w[1], vy = -sb * w[0] + cb * w[1];
    if (h > 0) {
        double F[NX][NX] = {{0}}, Q[NX] = {0};
        for (int i = 0; i < NX; i++)
            F[i][i] = 1;
        F[0][4] = h * (-sb * w[0] + cb * w[1]);
        F[1][4] = h * (-cb * w[0] - sb * w[1]);
        n->X[0] += h * vx;
        n->X[1] += h * vy;
        if (!lock) {
            F[0][2] = F[1][3] = h;
            n->X[0] += h * n->X[2];
            n->X[1] += h * n->X[3];
        }
        const double qp = pos_q_rate(n, hypot(w[0], w[1]), lock) * h;
        Q[0] = Q[1] = qp;
        Q[2] = Q[3] = n->q_current * h;
        const double walk = n->sens->perfect ? 0 : n->sens->m[GNC_SENSOR_COMPASS].walk;
        Q[4] = sq(walk) * h;
        predict_cov(n->P, F, Q);
        if (n->tan) {
            n->tan->disp[0] += h * w[0];
            n->tan->disp[1] += h * w[1];
            if (!lock) {
                n->tan->water_s += h;
                n->tan->cur_disp[0] += h * n->X[2];
                n->tan->cur_disp[1] += h * n->X[3];
            }
            n->tan->q_acc += qp;
        }
    }
    const gnc_noise_model *dv = &n->sens->m[GNC_SENSOR_DVL];
    /* Bottom lock: ground minus water track is the current. It is seen
     * through the compass's bias (Rz(b) c), but that rotation, |c| b, is far
     * below the tracks' noise, and letting the measurement inform b would
     * make the filter explain every turn of a tidal current by a compass
     * bias: the difference is turned by the estimated bias and measures c
     * alone. */
    if (lock && (m->fresh & (1u << GNC_SENSOR_DVL))) {
        double wg[2], ww[2];
        world_h(m, m->dvl_ground, wg);
        world_h(m, m->dvl_water, ww);
        const double dx = wg[0] - ww[0], dy = wg[1] - ww[1];
        const double z[2] = {cb * dx + sb * dy, -sb * dx + cb * dy};
        double H[2][NX] = {{0, 0, 1, 0, 0}, {0, 0, 0, 1, 0}};
        const double r = n->sens->perfect ? 1e-6 : sq(dv->white) + sq(dv->water) + 1e-8;
        const double innov[2] = {z[0] - n->X[2], z[1] - n->X[3]};
        update2(n, H, innov, r);
    }
    if (m->gps_valid && (m->fresh & (1u << GNC_SENSOR_GPS))) {
        double H[2][NX] = {{1, 0, 0, 0, 0}, {0, 1, 0, 0, 0}};
        const double sg = n->sens->perfect ? 0.1 : n->sens->m[GNC_SENSOR_GPS].white;
        const double innov[2] = {m->gps[0] - n->X[0], m->gps[1] - n->X[1]};
        update2(n, H, innov, sq(sg));
        n->gps_fixes++;
        if (n->tan) { /* the particles start again about the fixed estimate */
            gnc_tan *t = n->tan;
            for (int i = 0; i < t->n; i++) {
                t->x[i] = n->X[0] + sqrt(n->P[0][0]) * gnc_rng_normal(&t->rng);
                t->y[i] = n->X[1] + sqrt(n->P[1][1]) * gnc_rng_normal(&t->rng);
                t->w[i] = 1.0 / t->n;
            }
            t->disp[0] = t->disp[1] = t->cur_disp[0] = t->cur_disp[1] = 0;
            t->water_s = t->q_acc = 0;
        }
    }
    if (n->tan && m->t >= n->tan->t_next) {
        n->tan->t_next = m->t + n->tan->interval;
        tan_update(n, m, env);
    }
    report_sigma(n);
}

/* ------------------------------------------------------------------------
 * Terrain-aided navigation: the particle filter
 * ---------------------------------------------------------------------- */

/* The log-likelihood of one measured range r against the predicted rp with
 * variance var; a range the chart cannot give (rp 0) is an outlier. A
 * small uniform floor keeps one bad beam from killing a particle. */
static double range_loglik(double r, double rp, double var)
{
    if (r <= 0)
        return 0;
    const double e2 = rp > 0 ? sq(r - rp) / var : 1e9;
    return log(exp(-0.5 * e2) + 1e-3);
}

static void beam_world(const gnc_meas *m, int b, double d[3])
{
    static const double sa = 0.5, ca = 0.86602540378443865;
    static const double dirs[4][3] = {{sa, 0, ca}, {-sa, 0, ca}, {0, -sa, ca}, {0, sa, ca}};
    for (int i = 0; i < 3; i++)
        d[i] = m->R[i][0] * dirs[b][0] + m->R[i][1] * dirs[b][1] + m->R[i][2] * dirs[b][2];
}

/* Systematic resampling, then regularisation: every copy jittered by a
 * Gaussian kernel of the posterior's spread (sx, sy, sb), the bandwidth
 * (4 / (N (d + 2)))^(1 / (d + 4)) of Silverman's rule for d = 2, so that
 * copies of one particle part without widening the posterior much. */
static void tan_resample(gnc_tan *t, double sx, double sy, double sb)
{
    const int N = t->n;
    double *nx = t->tmp, *ny = t->tmp + N, *nb = t->tmp + 2 * N;
    const double step = 1.0 / N;
    double u = step * gnc_rng_uniform(&t->rng), c = t->w[0];
    int i = 0;
    for (int j = 0; j < N; j++) {
        while (u > c && i < N - 1)
            c += t->w[++i];
        nx[j] = t->x[i];
        ny[j] = t->y[i];
        nb[j] = t->b[i];
        u += step;
    }
    const double h = pow(4.0 / (N * 4.0), 1.0 / 6.0);
    const double jx = h * (sx > 0.05 ? sx : 0.05), jy = h * (sy > 0.05 ? sy : 0.05);
    for (int j = 0; j < N; j++) {
        t->x[j] = nx[j] + jx * gnc_rng_normal(&t->rng);
        t->y[j] = ny[j] + jy * gnc_rng_normal(&t->rng);
        t->b[j] = nb[j] + h * sb * gnc_rng_normal(&t->rng);
        t->w[j] = step;
    }
}

/* The effective sample size of weights w_i exp(alpha l_i) (l relative to its max). */
static double ess_at(const gnc_tan *t, const double *l, double alpha)
{
    double s = 0, s2 = 0;
    for (int i = 0; i < t->n; i++) {
        const double w = t->w[i] * exp(alpha * l[i]);
        s += w;
        s2 += w * w;
    }
    return s2 > 0 ? s * s / s2 : 0;
}

/* The cloud's weighted mean and covariance into the Kalman filter's
 * position and bias (their cross-covariances with the current dropped). */
static void tan_estimate(gnc_nav *n, double *sx, double *sy, double *sb)
{
    const gnc_tan *t = n->tan;
    double mx = 0, my = 0, mb = 0;
    for (int i = 0; i < t->n; i++) {
        mx += t->w[i] * t->x[i];
        my += t->w[i] * t->y[i];
        mb += t->w[i] * t->b[i];
    }
    double cxx = 0, cyy = 0, cxy = 0, cbb = 0;
    for (int i = 0; i < t->n; i++) {
        const double dx = t->x[i] - mx, dy = t->y[i] - my, db = t->b[i] - mb;
        cxx += t->w[i] * dx * dx;
        cyy += t->w[i] * dy * dy;
        cxy += t->w[i] * dx * dy;
        cbb += t->w[i] * db * db;
    }
    n->X[0] = mx;
    n->X[1] = my;
    n->X[4] = mb;
    for (int i = 0; i < NX; i++)
        if (i != 2 && i != 3)
            for (int j = 0; j < NX; j++)
                n->P[i][j] = n->P[j][i] = 0;
    n->P[0][0] = cxx + 1e-6;
    n->P[1][1] = cyy + 1e-6;
    n->P[0][1] = n->P[1][0] = cxy;
    n->P[4][4] = cbb + 1e-12;
    *sx = sqrt(cxx);
    *sy = sqrt(cyy);
    *sb = sqrt(cbb);
}

/* The particles spread afresh about the estimate with 1-sigma `spread` in x
 * and y (the bias keeps its own spread), equal weights. */
static void tan_respread(gnc_nav *n, double spread)
{
    gnc_tan *t = n->tan;
    const double cx = n->X[0], cy = n->X[1];
    for (int i = 0; i < t->n; i++) {
        t->x[i] = cx + spread * gnc_rng_normal(&t->rng);
        t->y[i] = cy + spread * gnc_rng_normal(&t->rng);
        t->w[i] = 1.0 / t->n;
    }
    double sx, sy, sb;
    tan_estimate(n, &sx, &sy, &sb);
}

/* Chi-square(nu)'s 0.999 point (Wilson and Hilferty's cube, within 1 % for
 * nu >= 5). */
static double chi2_999(double nu)
{
    const double a = 2.0 / (9.0 * nu), c = 1.0 - a + 3.090 * sqrt(a);
    return nu * c * c * c;
}

/* Divergence. The best particle's log-likelihood lbest over `ranges`
 * ranges says whether any place in the cloud explains them: a consistent
 * range scores about -0.5 (its chi-square(1) mean), a 3-sigma one -4.4, an
 * outlier -6.9 (the 1e-3 floor). A mean per range below TAN_LOST_LL (every
 * range 2.6 sigma off, or most of them outliers) from even the best of the
 * particles is inconsistent: the measurement is gated out (the cloud keeps
 * its prediction and only grows), and TAN_BAD_RUN of them in a row (or the
 * sequential test below) mean the cloud has lost the vehicle: the particles
 * are spread again about the estimate, TAN_SPREAD_MIN m or four times the
 * cloud's sigma, doubling at each loss until one recovery (to
 * TAN_SPREAD_MAX), and the filter states that spread as its uncertainty;
 * detection waits TAN_HOLD updates while the new cloud narrows (its sparse
 * particles need not fit at first).
 * Returns 1 when the update should go on with these ranges. */
#define TAN_LOST_LL (-3.5)
static int tan_consistent(gnc_nav *n, double lbest, int ranges)
{
    gnc_tan *t = n->tan;
    const int ok = lbest >= TAN_LOST_LL * ranges;
    if (t->hold > 0) {
        t->hold--;
        t->win_n = 0;
        return 1;
    }
    /* The sequential test: a misfit too small to gate one update (a cloud
     * lost over gentle relief) still shows over TAN_WINDOW updates. At the
     * true position the sum of the ranges' normalised residuals is a
     * chi-square(ranges) under the model (the chart's map_sigma counted as
     * real error), and the best particle fits no worse, so the window's sum
     * exceeds chi-square(its ranges)'s 0.999 point only when no particle is
     * near the vehicle (or the filter has made itself overconfident). */
    t->win[t->win_n % TAN_WINDOW] = -2 * lbest;
    t->win_k[t->win_n % TAN_WINDOW] = ranges;
    t->win_n++;
    double wsum = 0;
    int wk = 0;
    for (int i = 0; i < TAN_WINDOW; i++) {
        wsum += t->win[i];
        wk += t->win_k[i];
    }
    const int drift = t->win_n >= TAN_WINDOW && wsum > chi2_999(wk);
    if (ok && !drift) {
        t->bad_run = 0;
        if (t->spread > 0 && ++t->good_run >= TAN_BAD_RUN &&
            sqrt(0.5 * (n->P[0][0] + n->P[1][1])) < 0.1 * t->spread) {
            n->tan_recoveries++;
            n->tan_event = 2;
            n->tan_event_chi2 = -2 * lbest / ranges;
            n->tan_event_sigma = sqrt(0.5 * (n->P[0][0] + n->P[1][1]));
            t->spread = t->next_spread = 0;
        }
        return 1;
    }
    t->good_run = 0;
    double sx, sy, sb;
    if (ok) { /* drift alone: the update is not an outlier, the cloud is lost */
        t->bad_run = TAN_BAD_RUN;
    } else {
        tan_estimate(n, &sx, &sy, &sb); /* the prediction stands: the cloud has only grown */
        if (++t->bad_run < TAN_BAD_RUN)
            return 0;
    }
    tan_estimate(n, &sx, &sy, &sb);
    double spread = 4 * (sx > sy ? sx : sy);
    if (spread < TAN_SPREAD_MIN)
        spread = TAN_SPREAD_MIN;
    if (spread < t->next_spread)
        spread = t->next_spread;
    if (spread > TAN_SPREAD_MAX)
        spread = TAN_SPREAD_MAX;
    t->spread = spread;
    t->next_spread = 2 * spread;
    t->bad_run = 0;
    t->hold = TAN_HOLD;
    t->win_n = 0;
    tan_respread(n, spread);
    n->tan_divergences++;
    n->tan_event = 1;
    n->tan_event_chi2 = -2 * lbest / ranges;
    n->tan_event_sigma = spread;
    return 0;
}

static void tan_update(gnc_nav *n, const gnc_meas *m, const dyn_env *env)
{
    gnc_tan *t = n->tan;
    const int N = t->n;
    const double sq_acc = sqrt(t->q_acc);
    const double walk = n->sens->perfect ? 0 : n->sens->m[GNC_SENSOR_COMPASS].walk;
    const double sbw = walk * sqrt(t->interval);
    /* Move every particle by the displacement seen through its own bias. */
    for (int i = 0; i < N; i++) {
        const double c = cos(t->b[i]), s = sin(t->b[i]);
        t->x[i] += c * t->disp[0] + s * t->disp[1] + t->cur_disp[0] +
                   sq_acc * gnc_rng_normal(&t->rng);
        t->y[i] += -s * t->disp[0] + c * t->disp[1] + t->cur_disp[1] +
                   sq_acc * gnc_rng_normal(&t->rng);
        if (sbw > 0)
            t->b[i] += sbw * gnc_rng_normal(&t->rng);
    }
    t->disp[0] = t->disp[1] = t->cur_disp[0] = t->cur_disp[1] = 0;
    t->water_s = t->q_acc = 0;
    /* Weigh them by the ranges. */
    const gnc_sensor_config *c = n->sens;
    const gnc_noise_model *am = &c->m[GNC_SENSOR_ALTIMETER], *dv = &c->m[GNC_SENSOR_DVL];
    const double sdep = c->perfect ? 0 : c->m[GNC_SENSOR_DEPTH].white;
    double dirs[5][3], meas[5], var[5], maxr[5];
    int k = 0;
    if (m->alt_range > 0) {
        dirs[k][0] = m->R[0][2];
        dirs[k][1] = m->R[1][2];
        dirs[k][2] = m->R[2][2];
        meas[k] = m->alt_range;
        var[k] = sq(t->map_sigma) + sq(sdep) +
                 (c->perfect ? 0.01 : sq(am->white) + sq(am->scale * m->alt_range));
        maxr[k] = am->range > 0 ? am->range : 150;
        k++;
    }
    for (int b = 0; b < 4; b++)
        if (m->dvl_beam[b] > 0) {
            beam_world(m, b, dirs[k]);
            meas[k] = m->dvl_beam[b];
            var[k] = sq(t->map_sigma) + sq(sdep) +
                     (c->perfect ? 0.01 : sq(dv->scale * m->dvl_beam[b] + 0.05));
            maxr[k] = dv->range > 0 ? dv->range : 200;
            k++;
        }
    if (k == 0 || !env)
        return;
    /* l: each particle's log-likelihood of the ranges, relative to the best.
     * The predicted footprints iterate from the measured range: for the
     * particles that matter (near the truth) two floor queries converge. */
    double *l = t->tmp;
    double lmax = -INFINITY;
    const int ranges = k;
    for (int i = 0; i < N; i++) {
        const double p[3] = {t->x[i], t->y[i], m->depth};
        double li = 0;
        for (int j = 0; j < k; j++)
            li += range_loglik(
                meas[j], gnc_floor_range(env, p, dirs[j], 1.5 * maxr[j], meas[j], 2), var[j]);
        l[i] = li;
        if (li > lmax)
            lmax = li;
    }
    for (int i = 0; i < N; i++)
        l[i] -= lmax;
    if (!tan_consistent(n, lmax, ranges)) /* divergence: gated, or the cloud re-spread */
        return;
    /* Tempering: when the ranges would leave fewer than N/3 effective
     * particles (a likelihood far narrower than the cloud: the first fixes
     * from an uncertain start), only the fraction alpha of their
     * information is taken, so that the cloud narrows over several updates
     * instead of collapsing on the particle that happened to lie nearest.
     * Information left out makes the filter cautious, never overconfident. */
    double alpha = 1.0;
    if (ess_at(t, l, 1.0) < N / 3.0) {
        double lo = 0, hi = 1;
        for (int it = 0; it < 12; it++) {
            const double mid = 0.5 * (lo + hi);
            if (ess_at(t, l, mid) < N / 3.0)
                hi = mid;
            else
                lo = mid;
        }
        alpha = lo;
    }
    t->alpha = alpha;
    double sum = 0;
    for (int i = 0; i < N; i++) {
        t->w[i] *= exp(alpha * l[i]);
        sum += t->w[i];
    }
    double ess_inv = 0;
    for (int i = 0; i < N; i++) {
        t->w[i] /= sum;
        ess_inv += t->w[i] * t->w[i];
    }
    /* The estimate: the weighted mean and covariance; resampled when the
     * effective size falls below N/2 (after the estimate: its spread sets
     * the kernel's). */
    double sx, sy, sb;
    tan_estimate(n, &sx, &sy, &sb);
    if (1.0 / ess_inv < 0.5 * N)
        tan_resample(t, sx, sy, sb);
    n->tan_fixes++;
}
