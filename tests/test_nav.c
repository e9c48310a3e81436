/* SPDX-License-Identifier: MIT
 * Tests of issue 12's navigation half (gnc/gnc_sensors.c, gnc_navfilter.c,
 * gnc_current.c, gnc_navmission.c): each sensor's statistics against its
 * stated model (mean, deviation, correlation, the random walk's growth,
 * dropouts, rates), the DVL's bottom lock only within range, GPS only at
 * the surface, the filters' consistency over seeded runs (NEES), terrain-
 * aided fixes, the current field (and constant currents bit-identical
 * through it), and the bad mission items' file:line errors. */
#include "harness.h"
#include "harness_sim.h"

#include "gnc.h"

#include <stdlib.h>
#include <string.h>

static int flat_floor(void *ctx, double x, double y, double *depth, double n[3], int *mat)
{
    (void)x;
    (void)y;
    *depth = *(const double *)ctx;
    n[0] = n[1] = 0;
    n[2] = -1;
    *mat = DYN_MAT_SAND;
    return 1;
}

/* A floor with features in both directions (terrain-aided navigation needs
 * relief): 100 m deep, hills of +-12 m on a few hundred metres. */
static int hilly_floor(void *ctx, double x, double y, double *depth, double n[3], int *mat)
{
    (void)ctx;
    *depth = 100 + 8 * sin(x / 60.0) * cos(y / 85.0) + 4 * sin((x + 2 * y) / 37.0);
    n[0] = n[1] = 0;
    n[2] = -1;
    *mat = DYN_MAT_SAND;
    return 1;
}

static dyn_env sea_with_floor(dyn_floor_fn *fn, void *ctx)
{
    dyn_env e;
    dyn_env_world(&e, test_vehicle(), 1, 0, fn, ctx);
    return e;
}

static dyn_state state_at(double x, double y, double z, double theta_deg, double psi_deg, double u)
{
    dyn_state s = dyn_state_zero();
    s.pos[0] = x;
    s.pos[1] = y;
    s.pos[2] = z;
    dyn_state_set_euler(&s, 0, theta_deg * DYN_DEG, psi_deg * DYN_DEG);
    s.nu[0] = u;
    return s;
}

/* A config with every sensor exact except `id`, given `nm`. */
static gnc_sensor_config one_sensor(gnc_sensor_id id, gnc_noise_model nm)
{
    gnc_sensor_config c;
    gnc_sensor_defaults(&c);
    c.perfect = 0;
    for (int i = 0; i < GNC_SENSOR_COUNT; i++) {
        const double rate = c.m[i].rate, range = c.m[i].range;
        memset(&c.m[i], 0, sizeof c.m[i]);
        c.m[i].rate = rate;
        c.m[i].range = range;
    }
    c.m[id] = nm;
    return c;
}

static int test_rng(void)
{
    gnc_rng a, b, c;
    gnc_rng_seed(&a, 7, 1);
    gnc_rng_seed(&b, 7, 1);
    gnc_rng_seed(&c, 7, 2);
    int same = 1, differ = 0;
    for (int i = 0; i < 1000; i++) {
        const uint64_t x = gnc_rng_next(&a), y = gnc_rng_next(&b), z = gnc_rng_next(&c);
        same &= x == y;
        differ += x != z;
    }
    ENSURE(same);
    ENSURE(differ == 1000);
    const int N = 200000;
    double s = 0, s2 = 0, s4 = 0, u = 0;
    for (int i = 0; i < N; i++) {
        const double g = gnc_rng_normal(&a);
        s += g;
        s2 += g * g;
        s4 += g * g * g * g;
        u += gnc_rng_uniform(&a);
    }
    ENSURE_NEAR(s / N, 0, 4 / sqrt(N));
    ENSURE_NEAR(s2 / N, 1, 0.015);
    ENSURE_NEAR(s4 / N, 3, 0.1); /* Gaussian kurtosis */
    ENSURE_NEAR(u / N, 0.5, 0.005);
    return 0;
}

/* White noise and turn-on bias of the depth gauge: the mean error is the
 * drawn bias, the deviation the stated white noise, no correlation from one
 * sample to the next; over many seeds the biases have the stated deviation. */
static int test_depth_white_and_bias(void)
{
    const gnc_noise_model nm = {.bias = 0.5, .white = 0.1, .rate = 10};
    const gnc_sensor_config c = one_sensor(GNC_SENSOR_DEPTH, nm);
    const dyn_env env = sea_with_floor(NULL, NULL);
    const dyn_state s = state_at(0, 0, 40, 0, 0, 1.5);
    static gnc_sensors z;
    gnc_sensors_init(&z, &c, 11, 0);
    const int N = 20000;
    double sum = 0, sum2 = 0, lag = 0, prev = 0;
    for (int i = 0; i < N; i++) {
        gnc_meas m;
        gnc_sensors_sample(&z, i * 0.1, i * 0.1, &s, &env, &m);
        ENSURE(m.fresh & (1u << GNC_SENSOR_DEPTH));
        const double e = m.depth - 40 - z.s[GNC_SENSOR_DEPTH].bias[0];
        sum += e;
        sum2 += e * e;
        if (i)
            lag += e * prev;
        prev = e;
    }
    ENSURE_NEAR(sum / N, 0, 4 * 0.1 / sqrt(N));
    ENSURE_NEAR(sqrt(sum2 / N), 0.1, 0.003);
    ENSURE(fabs(lag / (N - 1) / (sum2 / N)) < 0.03);
    double b2 = 0;
    const int seeds = 2000;
    for (int k = 0; k < seeds; k++) {
        gnc_sensors_init(&z, &c, (uint64_t)k, 3);
        b2 += z.s[GNC_SENSOR_DEPTH].bias[0] * z.s[GNC_SENSOR_DEPTH].bias[0];
    }
    ENSURE_NEAR(sqrt(b2 / seeds), 0.5, 0.5 * 0.05);
    return 0;
}

/* The compass's random walk: the bias's variance grows as walk^2 t, its
 * increments are independent. */
static int test_compass_random_walk(void)
{
    const gnc_noise_model nm = {.walk = 0.1 * DYN_DEG, .rate = 10};
    const gnc_sensor_config c = one_sensor(GNC_SENSOR_COMPASS, nm);
    const dyn_env env = sea_with_floor(NULL, NULL);
    const dyn_state s = state_at(0, 0, 40, 0, 30, 1.5);
    static gnc_sensors z;
    const int seeds = 300;
    double v50 = 0, v200 = 0, cov = 0;
    for (int k = 0; k < seeds; k++) {
        gnc_sensors_init(&z, &c, (uint64_t)k, 0);
        double e50 = 0, e200 = 0;
        for (int i = 0; i <= 2000; i++) {
            gnc_meas m;
            gnc_sensors_sample(&z, i * 0.1, i * 0.1, &s, &env, &m);
            if (i == 500)
                e50 = m.psi - 30 * DYN_DEG;
            if (i == 2000)
                e200 = m.psi - 30 * DYN_DEG;
        }
        v50 += e50 * e50;
        v200 += e200 * e200;
        cov += e50 * (e200 - e50);
    }
    const double w2 = (0.1 * DYN_DEG) * (0.1 * DYN_DEG);
    ENSURE_NEAR(v50 / seeds / (w2 * 50), 1, 0.2);
    ENSURE_NEAR(v200 / seeds / (w2 * 200), 1, 0.2);
    /* increments after t = 50 s uncorrelated with the walk until then */
    ENSURE(fabs(cov / seeds) / sqrt(v50 / seeds * (v200 - v50) / seeds) < 0.2);
    return 0;
}

/* Update rate and dropouts: a 5 Hz DVL sampled at 10 Hz is fresh every
 * other update; with dropout 0.3, 30 % of its samples are lost. */
static int test_rate_and_dropout(void)
{
    double depth = 60;
    const dyn_env env = sea_with_floor(flat_floor, &depth);
    const dyn_state s = state_at(0, 0, 30, 0, 0, 1.5);
    static gnc_sensors z;
    gnc_noise_model nm = {.white = 0.003, .rate = 5, .range = 200};
    gnc_sensor_config c = one_sensor(GNC_SENSOR_DVL, nm);
    gnc_sensors_init(&z, &c, 5, 0);
    int fresh = 0;
    for (int i = 0; i < 1000; i++) {
        gnc_meas m;
        gnc_sensors_sample(&z, i * 0.1, i * 0.1, &s, &env, &m);
        fresh += (m.fresh >> GNC_SENSOR_DVL) & 1u;
    }
    ENSURE(fresh == 500);
    nm.dropout = 0.3;
    c = one_sensor(GNC_SENSOR_DVL, nm);
    gnc_sensors_init(&z, &c, 5, 0);
    fresh = 0;
    const int N = 40000;
    for (int i = 0; i < N; i++) {
        gnc_meas m;
        gnc_sensors_sample(&z, i * 0.2, i * 0.2, &s, &env, &m);
        fresh += (m.fresh >> GNC_SENSOR_DVL) & 1u;
    }
    ENSURE_NEAR(1.0 - (double)fresh / N, 0.3, 4 * sqrt(0.3 * 0.7 / N));
    ENSURE(z.s[GNC_SENSOR_DVL].samples == N);
    return 0;
}

/* Bottom lock only when the floor is within the DVL's range along its
 * beams (30 deg off the vertical): over the ground then (water velocity plus
 * the current), through the water otherwise. */
static int test_dvl_lock_within_range(void)
{
    double depth = 100;
    dyn_env env = sea_with_floor(flat_floor, &depth);
    env.current[0] = 0.2;
    env.current[1] = -0.1;
    const dyn_state s = state_at(0, 0, 50, 0, 90, 1.5); /* heading east, 50 m up */
    const double slant = 50 / cos(30 * DYN_DEG);         /* 57.7 m */
    static gnc_sensors z;
    gnc_sensor_config c;
    gnc_sensor_defaults(&c); /* perfect */
    c.m[GNC_SENSOR_DVL].range = slant + 1;
    gnc_sensors_init(&z, &c, 1, 0);
    gnc_meas m;
    gnc_sensors_sample(&z, 0, 0, &s, &env, &m);
    ENSURE(m.dvl_bottom);
    for (int b = 0; b < 4; b++)
        ENSURE_NEAR(m.dvl_beam[b], slant, 0.01);
    /* heading east: body x is east, body y south; the current (0.2 N, -0.1 E) */
    ENSURE_NEAR(m.dvl_ground[0], 1.5 - 0.1, 1e-9);
    ENSURE_NEAR(m.dvl_ground[1], -0.2, 1e-9);
    ENSURE_NEAR(m.dvl_water[0], 1.5, 1e-12);
    c.m[GNC_SENSOR_DVL].range = slant - 1;
    gnc_sensors_init(&z, &c, 1, 0);
    gnc_sensors_sample(&z, 0, 0, &s, &env, &m);
    ENSURE(!m.dvl_bottom);
    ENSURE(m.dvl_beam[0] == 0);
    /* and noisy: the same rule, ground-track noise at the stated level */
    c.perfect = 0;
    c.m[GNC_SENSOR_DVL].range = slant + 1;
    c.m[GNC_SENSOR_DVL].dropout = 0;
    c.m[GNC_SENSOR_DVL].scale = 0;
    gnc_sensors_init(&z, &c, 2, 0);
    double s2 = 0;
    const int N = 4000;
    for (int i = 0; i < N; i++) {
        gnc_sensors_sample(&z, i * 0.2, i * 0.2, &s, &env, &m);
        ENSURE(m.dvl_bottom);
        s2 += (m.dvl_ground[1] + 0.2) * (m.dvl_ground[1] + 0.2);
    }
    ENSURE_NEAR(sqrt(s2 / N), c.m[GNC_SENSOR_DVL].white, 0.1 * c.m[GNC_SENSOR_DVL].white);
    /* the altimeter's slant range along body z, pitched 10 deg */
    const dyn_state sp = state_at(0, 0, 50, 10, 0, 1.5);
    gnc_sensor_defaults(&c);
    gnc_sensors_init(&z, &c, 1, 0);
    gnc_sensors_sample(&z, 0, 0, &sp, &env, &m);
    ENSURE_NEAR(m.alt_range, 50 / cos(10 * DYN_DEG), 0.01);
    return 0;
}

/* GPS only with the antenna out of the water (depth below its range). */
static int test_gps_only_at_surface(void)
{
    const dyn_env env = sea_with_floor(NULL, NULL);
    gnc_sensor_config c;
    gnc_sensor_defaults(&c);
    c.perfect = 0;
    static gnc_sensors z;
    gnc_sensors_init(&z, &c, 3, 0);
    gnc_meas m;
    int fixes = 0;
    double s2 = 0;
    for (int i = 0; i < 2000; i++) {
        const dyn_state s = state_at(100, 50, i % 2 ? 0.2 : 3.0, 0, 0, 1.0);
        gnc_sensors_sample(&z, i * 1.0, i * 1.0, &s, &env, &m);
        if (i % 2 == 0) {
            ENSURE(!m.gps_valid);
            ENSURE(!(m.fresh & (1u << GNC_SENSOR_GPS)));
        } else if (m.fresh & (1u << GNC_SENSOR_GPS)) {
            fixes++;
            s2 += (m.gps[0] - 100) * (m.gps[0] - 100);
        }
    }
    ENSURE(fixes > 900 && fixes < 1000); /* 5 % dropouts */
    /* white 2.5 m and a turn-on bias of 0 by default */
    ENSURE_NEAR(sqrt(s2 / fixes), c.m[GNC_SENSOR_GPS].white, 0.15);
    /* the open world has no surface: no GPS */
    const dyn_env open = {0}; /* all zero: no surface, no floor */
    const dyn_state up = state_at(0, 0, 0.1, 0, 0, 1.0);
    gnc_sensors_init(&z, &c, 3, 0);
    gnc_sensors_sample(&z, 0, 0, &up, &open, &m);
    ENSURE(!m.gps_valid);
    return 0;
}

/* The current field: keyframes, depth profile, tide, jet; only the known
 * parts for the navigator. */
static int test_current_field(void)
{
    const char *text = "start x=0 y=0 z=10\n"
                       "current speed=0.2 toward=0 known=1\n"
                       "current_at t=100 speed=0.4 toward=90\n"
                       "current_depth z=0 scale=1\n"
                       "current_depth z=100 scale=0.5\n"
                       "current_tide speed=0.1 toward=90 period=400\n"
                       "current_jet x=0 y=0 heading=0 width=50 speed=0.3 known=1\n"
                       "goto x=10 y=0 z=10\n";
    gnc_mission m;
    gnc_error err;
    ENSURE(gnc_mission_parse(text, strlen(text), "c", &m, &err) == 0);
    ENSURE(m.field.active && m.field.nkeys == 1 && m.field.nlayers == 2);
    double c[3];
    const double far[3] = {0, 1000, 0}; /* out of the jet */
    gnc_current_eval(&m.field, 50, far, 0, c);
    /* half-way between (0.2, 0) and (0, 0.4), plus the tide at 50/400 of its period */
    ENSURE_NEAR(c[0], 0.1, 1e-12);
    ENSURE_NEAR(c[1], 0.2 + 0.1 * sin(2 * DYN_PI * 50 / 400), 1e-12);
    const double deep[3] = {0, 1000, 50};
    double cd[3];
    gnc_current_eval(&m.field, 50, deep, 0, cd);
    ENSURE_NEAR(cd[0], 0.75 * c[0], 1e-12);
    const double axis[3] = {500, 50, 0}; /* 50 m off the axis: exp(-1) of the jet */
    gnc_current_eval(&m.field, 200, axis, 0, c);
    ENSURE_NEAR(c[0], 0.3 * exp(-1.0), 1e-12);
    ENSURE_NEAR(c[1], 0.4 + 0.1 * sin(DYN_PI), 1e-12);
    /* what the navigator is told: the known base (the key frame is not) and the jet */
    gnc_current_eval(&m.field, 200, axis, 1, c);
    ENSURE_NEAR(c[0], 0.2 + 0.3 * exp(-1.0), 1e-12);
    ENSURE_NEAR(c[1], 0, 1e-12);
    gnc_mission_free(&m);
    return 0;
}

static void const_field(void *ctx, double t, const double pos[3], double out[3])
{
    (void)t;
    (void)pos;
    memcpy(out, ctx, 3 * sizeof(double));
}

/* A field that is a constant gives the bits of the constant current, and a
 * time-varying field moves the vehicle by its integral. */
static int test_current_field_in_dynamics(void)
{
    dyn_env a = sea_with_floor(NULL, NULL), b = a;
    double cur[3] = {0.13, -0.21, 0.01};
    memcpy(a.current, cur, sizeof cur);
    b.current_fn = const_field;
    b.current_ctx = cur;
    dyn_state sa = state_at(0, 0, 20, 0, 30, 1.5), sb = sa;
    dyn_command cmd = {{0.1, 0.05, 0, 0, 1000}};
    for (int i = 0; i < 500; i++) {
        ENSURE(dyn_step(test_vehicle(), &sa, &cmd, &a, 0.01, DYN_RK4, NULL, NULL, NULL, NULL) ==
               DYN_OK);
        b.t = i * 0.01;
        ENSURE(dyn_step(test_vehicle(), &sb, &cmd, &b, 0.01, DYN_RK4, NULL, NULL, NULL, NULL) ==
               DYN_OK);
    }
    ENSURE(memcmp(&sa, &sb, sizeof sa) == 0);
    return 0;
}

/* Fly a mission with dyn_step in env; the mean NEES of the navigator's
 * estimate over the run (x and y, 2 dof) and the largest error. */
typedef struct nav_run {
    double nees_mean, nees_end, err_max, err_end, sigma_end;
    double nees_over; /* the share of rows beyond chi-square(2)'s 99 % point, 9.21 */
    double mark_t, err_mark, nees_mark; /* at the row at mark_t s (fly_mark) */
    long gps, tan;
    int particles; /* the cloud at the end, its weights summing to 1 */
    int diverged, recovered; /* nav_diverged and nav_recovered events */
    double t_diverged, t_recovered; /* the first of each, s */
} nav_run;

static int fly_mark(const char *text, const dyn_env *env0, uint64_t seed, double seconds,
                    double mark_t, nav_run *out)
{
    static gnc_mission m;
    static gnc_pilot p;
    gnc_error err;
    if (gnc_mission_parse(text, strlen(text), "f", &m, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    dyn_env env = *env0;
    memcpy(env.current, m.current, sizeof env.current);
    if (m.field.active) {
        env.current_fn = gnc_current_fn;
        env.current_ctx = &m.field;
    }
    if (gnc_pilot_init(&p, &m, test_vehicle(), &env, 0.01, 10, -1, &err) != 0 ||
        gnc_pilot_seed(&p, seed, 0, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        gnc_mission_free(&m);
        return -1;
    }
    dyn_state s = m.start;
    dyn_command cmd = m.start_cmd;
    double nees = 0;
    long nn = 0, over = 0;
    memset(out, 0, sizeof *out);
    out->mark_t = mark_t;
    const long steps = lround(seconds / 0.01);
    for (long n = 0; n < steps && p.phase != GNC_PHASE_DONE; n++) {
        env.t = (double)n * 0.01;
        gnc_pilot_control(&p, (uint64_t)n, &s, &cmd);
        if (dyn_step(test_vehicle(), &s, &cmd, &env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL) != DYN_OK)
            break;
        gnc_event e;
        while (gnc_pilot_next_event(&p, &e)) {
            if (strcmp(e.kind, "nav_diverged") == 0 && out->diverged++ == 0)
                out->t_diverged = e.t;
            if (strcmp(e.kind, "nav_recovered") == 0 && out->recovered++ == 0)
                out->t_recovered = e.t;
            if (getenv("NAVDBG") && strncmp(e.kind, "nav_", 4) == 0)
                fprintf(stderr, "%.1f %s %s\n", e.t, e.kind, e.detail);
        }
        if (n % 10 == 9) {
            gnc_report r;
            gnc_pilot_report(&p, &s, &r);
            const double ex = r.nav[0] - s.pos[0], ey = r.nav[1] - s.pos[1];
            const double q = ex * ex / (r.nav_sigma[0] * r.nav_sigma[0]) +
                             ey * ey / (r.nav_sigma[1] * r.nav_sigma[1]);
            nees += q;
            nn++;
            over += q > 9.21;
            out->nees_end = q;
            if (mark_t > 0 && env.t <= mark_t) {
                out->err_mark = hypot(ex, ey);
                out->nees_mark = q;
            }
            out->err_end = hypot(ex, ey);
            out->sigma_end = hypot(r.nav_sigma[0], r.nav_sigma[1]);
            if (out->err_end > out->err_max)
                out->err_max = out->err_end;
            if (getenv("NAVDBG") && n % 2000 == 1999) /* NAVDBG=1: the error every 20 s */
                fprintf(stderr, "t %.0f err %.2f %.2f sig %.2f %.2f nees %.1f\n", env.t, ex, ey,
                        r.nav_sigma[0], r.nav_sigma[1], q);
        }
    }
    out->nees_mean = nn ? nees / (double)nn : 0;
    out->nees_over = nn ? (double)over / (double)nn : 0;
    out->gps = p.nav.gps_fixes;
    out->tan = p.nav.tan_fixes;
    const double *px, *py, *pw;
    out->particles = gnc_nav_particles(&p.nav, &px, &py, &pw);
    double wsum = 0;
    for (int i = 0; i < out->particles; i++)
        wsum += pw[i];
    if (out->particles && fabs(wsum - 1) > 1e-9)
        out->particles = -1;
    gnc_pilot_free(&p);
    gnc_mission_free(&m);
    return 0;
}

static int fly(const char *text, const dyn_env *env0, uint64_t seed, double seconds, nav_run *out)
{
    return fly_mark(text, env0, seed, seconds, 0, out);
}

/* The consistency tests' runs: the mission flown with seeds seed0,
 * seed0 + 1, ... (n of them), run k's figures in runs[k]. */
static int fly_seeds(const char *text, const dyn_env *env, uint64_t seed0, int n, double seconds,
                     double mark_t, nav_run *runs)
{
    for (int k = 0; k < n; k++)
        ENSURE(fly_mark(text, env, seed0 + (uint64_t)k, seconds, mark_t, &runs[k]) == 0);
    return 0;
}

/* The mean over n runs of each error, sigma and NEES figure (the counts
 * and event times are each run's own: check them run by run). */
static nav_run nav_mean(const nav_run *runs, int n)
{
    nav_run m = {0};
    for (int k = 0; k < n; k++) {
        m.nees_mean += runs[k].nees_mean;
        m.nees_end += runs[k].nees_end;
        m.err_max += runs[k].err_max;
        m.err_end += runs[k].err_end;
        m.sigma_end += runs[k].sigma_end;
        m.nees_over += runs[k].nees_over;
        m.err_mark += runs[k].err_mark;
        m.nees_mark += runs[k].nees_mark;
    }
    m.nees_mean /= n;
    m.nees_end /= n;
    m.err_max /= n;
    m.err_end /= n;
    m.sigma_end /= n;
    m.nees_over /= n;
    m.err_mark /= n;
    m.nees_mark /= n;
    return m;
}

/* The DVL filter is consistent: over seeded runs in an unknown current,
 * the estimation error squared normalised by the stated covariance averages
 * about 2 (x and y); dead reckoning in the same current is far off. */
static int test_dvl_filter_consistent(void)
{
    double depth = 80;
    const dyn_env env = sea_with_floor(flat_floor, &depth);
    const char *fmt = "start x=0 y=0 z=40 psi=0 u=1.5\n"
                      "current speed=0.25 toward=120\n"
                      "current_tide speed=0.1 toward=0 period=600\n"
                      "sensors noisy\n"
                      "navigation %s\n"
                      "survey x=0 y=0 length=300 width=100 spacing=100 heading=0 z=40\n";
    char text[900];
    snprintf(text, sizeof text, fmt, "dvl");
    enum { seeds = 12 };
    nav_run r[seeds];
    ENSURE(fly_seeds(text, &env, 1, seeds, 700, 0, r) == 0);
    for (int k = 0; k < seeds; k++) {
        if (getenv("NAVDBG"))
            fprintf(stderr, "seed %d: nees %.2f (run %.2f, %.3f beyond 9.21) err %.2f sigma %.2f\n",
                    k + 1, r[k].nees_end, r[k].nees_mean, r[k].nees_over, r[k].err_end,
                    r[k].sigma_end);
        ENSURE(r[k].err_max < 15);
        ENSURE(r[k].nees_over < 0.05); /* 1 % for a consistent filter; rows are correlated */
    }
    const nav_run mean = nav_mean(r, seeds);
    fprintf(stderr, "dvl: mean NEES at the end %.2f, over the runs %.2f, %.1f %% of rows beyond "
                    "chi-square(2)'s 99 %% point, %d seeds\n",
            mean.nees_end, mean.nees_mean, 100 * mean.nees_over, seeds);
    /* 12 runs x 2 dof: the mean of a chi-square(24) / 12 lies in [0.9, 3.5]
     * with probability 0.98 (its 0.998 interval is [0.68, 4.3]) */
    ENSURE(mean.nees_end > 0.9 && mean.nees_end < 3.5);
    nav_run dr;
    snprintf(text, sizeof text, fmt, "dead-reckoning");
    ENSURE(fly(text, &env, 1, 700, &dr) == 0);
    ENSURE(dr.err_end > 100); /* 0.25 m/s unknown for 700 s */
    return 0;
}

/* The DVL filter's stated growth is the true one where the compass's bias
 * dominates: a 2 deg turn-on bias (four times the default) over 600 m legs
 * out and back across a 0.2 m/s current, so that the error is the bias
 * times the distance from the start (about 20 m at the far end) rather than
 * the 2 m start uncertainty. Over 8 seeds the NEES at the far end and at
 * the end is in chi-square(16) / 8's 0.998 interval [0.5, 5]. */
static int test_dvl_heading_error_consistent(void)
{
    double depth = 80;
    const dyn_env env = sea_with_floor(flat_floor, &depth);
    const char *text = "start x=0 y=0 z=40 psi=0 u=1.5\n"
                       "current speed=0.2 toward=90\n"
                       "sensor compass bias=2\n"
                       "navigation dvl\n"
                       "goto x=600 y=0 z=40\n"
                       "goto x=600 y=100 z=40\n"
                       "goto x=0 y=100 z=40\n";
    enum { seeds = 8 };
    nav_run r[seeds]; /* the mark, 400 s: about the far end */
    ENSURE(fly_seeds(text, &env, 11, seeds, 900, 400, r) == 0);
    for (int k = 0; k < seeds && getenv("NAVDBG"); k++)
        fprintf(stderr, "seed %d: far err %.1f nees %.2f; end err %.1f sigma %.1f nees %.2f\n",
                k + 11, r[k].err_mark, r[k].nees_mark, r[k].err_end, r[k].sigma_end, r[k].nees_end);
    const nav_run mean = nav_mean(r, seeds);
    fprintf(stderr, "dvl, 2 deg compass bias: mean error at the far end %.1f m, mean NEES there "
                    "%.2f, at the end %.2f (%d seeds)\n",
            mean.err_mark, mean.nees_mark, mean.nees_end, seeds);
    ENSURE(mean.err_mark > 8); /* the bias, not the start, makes the error */
    ENSURE(mean.nees_mark > 0.5 && mean.nees_mark < 5);
    ENSURE(mean.nees_end > 0.5 && mean.nees_end < 5);
    return 0;
}

/* Terrain-aided navigation over relief: from a 25 m uncertain start the
 * particles find the position (the error falls well below the DVL filter's)
 * and stay consistent. */
static int test_tan_fixes_over_relief(void)
{
    const dyn_env env = sea_with_floor(hilly_floor, NULL);
    const char *tan = "start x=0 y=0 z=60 psi=0 u=1.5\n"
                      "current speed=0.2 toward=90\n"
                      "sensors noisy\n"
                      "navigation tan init_sigma=10 particles=300 interval=2\n"
                      "survey x=0 y=0 length=400 width=100 spacing=100 heading=0 z=60\n";
    const char *dvl = "start x=0 y=0 z=60 psi=0 u=1.5\n"
                      "current speed=0.2 toward=90\n"
                      "sensors noisy\n"
                      "navigation dvl init_sigma=10\n"
                      "survey x=0 y=0 length=400 width=100 spacing=100 heading=0 z=60\n";
    enum { seeds = 3 };
    nav_run a[seeds], b[seeds];
    ENSURE(fly_seeds(tan, &env, 1, seeds, 300, 0, a) == 0);
    ENSURE(fly_seeds(dvl, &env, 1, seeds, 300, 0, b) == 0);
    for (int k = 0; k < seeds; k++) {
        ENSURE(a[k].tan > 100);
        ENSURE(a[k].particles == 300);
        ENSURE(a[k].diverged == 0); /* no false alarm */
        ENSURE(a[k].nees_over < 0.05);
    }
    const nav_run ma = nav_mean(a, seeds), mb = nav_mean(b, seeds);
    fprintf(stderr, "tan: mean error %.2f m (sigma %.2f), dvl %.2f m, mean NEES %.2f\n",
            ma.err_end, ma.sigma_end, mb.err_end, ma.nees_mean);
    ENSURE(ma.sigma_end < 3); /* from 14 m (10 m each axis) */
    ENSURE(ma.err_end < 3);
    ENSURE(mb.err_end > 5); /* the DVL filter alone keeps its start error */
    ENSURE(ma.nees_mean > 0.05 && ma.nees_mean < 4);
    return 0;
}

/* Divergence: terrain-aided navigation started 50 m off with a stated
 * 2 m: the ranges fit no particle, the filter says so (nav_diverged), its
 * stated sigma widens to cover the error, the particles find the vehicle
 * again (nav_recovered) and end within their stated sigma; several seeds. */
static int test_tan_divergence_recovered(void)
{
    const dyn_env env = sea_with_floor(hilly_floor, NULL);
    const char *tan = "start x=0 y=0 z=60 psi=0 u=1.5\n"
                      "current speed=0.2 toward=90\n"
                      "sensors noisy\n"
                      "navigation tan init_sigma=2 init_dx=40 init_dy=-30 particles=300 interval=2\n"
                      "survey x=0 y=0 length=400 width=100 spacing=100 heading=0 z=60\n";
    enum { seeds = 3 };
    nav_run r[seeds];
    ENSURE(fly_seeds(tan, &env, 1, seeds, 400, 0, r) == 0);
    for (int k = 0; k < seeds; k++) {
        const nav_run *a = &r[k];
        fprintf(stderr, "seed %d: diverged %d (first at %.0f s), recovered %d (%.0f s), end error "
                        "%.2f m, sigma %.2f m, NEES %.2f\n",
                k + 1, a->diverged, a->t_diverged, a->recovered, a->t_recovered, a->err_end,
                a->sigma_end, a->nees_end);
        ENSURE(a->diverged >= 1 && a->t_diverged < 60); /* 5 updates of 2 s at the soonest */
        ENSURE(a->recovered >= 1 && a->t_recovered > a->t_diverged);
        ENSURE(a->err_end < 3);
        ENSURE(a->err_end < 3 * a->sigma_end);
    }
    /* 3 runs x 2 dof: chi-square(6) / 3 above 8 has p < 1e-4 */
    ENSURE(nav_mean(r, seeds).nees_end < 8);
    return 0;
}

/* GPS fixes at the surface pull the dvl filter to the position: a start
 * at the surface with a 30 m uncertain start, the first minute on top. */
static int test_gps_fix_at_surface(void)
{
    double depth = 80;
    const dyn_env env = sea_with_floor(flat_floor, &depth);
    const char *text = "start x=0 y=0 z=0 psi=0 u=1.5\n"
                       "sensors noisy\n"
                       "navigation dvl init_sigma=30\n"
                       "goto x=200 y=0 z=0\n";
    nav_run r;
    ENSURE(fly(text, &env, 4, 100, &r) == 0);
    ENSURE(r.gps > 20);
    ENSURE(r.sigma_end < 3);
    ENSURE(r.err_end < 6);
    return 0;
}

static int test_nav_mission_errors(void)
{
    static const struct {
        const char *text, *want;
    } cases[] = {
        {"start\nsensors\n", "m:2: sensors: expected"},
        {"start\nsensors fuzzy\n", "m:2: sensors: 'fuzzy'"},
        {"start\nsensors noisy\nsensors noisy\n", "m:3: sensors: given twice"},
        {"start\nsensor sonar white=1\n", "m:2: sensor: unknown sensor 'sonar'"},
        {"start\nsensor depth\n", "m:2: sensor depth: name at least one"},
        {"start\nsensor depth noise=1\n", "m:2: sensor depth: unknown key 'noise'"},
        {"start\nsensor depth white=-1\n", "m:2: sensor depth: white=-1 must not be negative"},
        {"start\nsensor depth range=10\n", "m:2: sensor depth: range= is for"},
        {"start\nsensor gps scale=0.1\n", "m:2: sensor gps: scale= is for"},
        {"start\nsensor altimeter water=0.1\n", "m:2: sensor altimeter: water= is for"},
        {"start\nsensor dvl dropout=1\n", "m:2: sensor dvl: dropout=1"},
        {"start\nsensor dvl rate=0\n", "m:2: sensor dvl: rate=0"},
        {"start\nsensor dvl white=x\n", "m:2: sensor dvl: white='x' is not a finite number"},
        {"start\nsensors perfect\nsensor dvl white=0.1\ngoto x=1 y=1 z=1\n",
         "m:2: sensors perfect, but line 3"},
        {"start\nnavigation\n", "m:2: navigation: expected"},
        {"start\nnavigation kalman\n", "m:2: navigation: 'kalman'"},
        {"start\nnavigation truth particles=100\n", "m:2: navigation truth: particles= is for"},
        {"start\nnavigation dvl particles=100\n", "m:2: navigation dvl: particles= is for tan"},
        {"start\nnavigation tan particles=5\n", "m:2: navigation: particles=5"},
        {"start\nnavigation tan particles=10.5\n", "m:2: navigation: particles=10.5"},
        {"start\nnavigation tan interval=0\n", "m:2: navigation: interval=0"},
        {"start\nnavigation dvl gain=1\n", "m:2: navigation: unknown key 'gain'"},
        {"start\nnavigation dead-reckoning init_dx=5\n",
         "m:2: navigation dead-reckoning: init_dx= is for the dvl and tan filters"},
        {"start\nnavigation dvl init_dy=north\n",
         "m:2: navigation: init_dy='north' is not a finite number"},
        {"start\nnavigation dvl init_dx=1 init_dx=2\n", "m:2: navigation: init_dx given twice"},
        {"start\ncurrent_at speed=1 toward=0\n", "m:2: current_at: t= is required"},
        {"start\ncurrent_at t=10 speed=1 toward=0\ncurrent_at t=5 speed=1 toward=0\n",
         "m:3: current_at: t=5 s must be after"},
        {"start\ncurrent_at t=10 speed=-1 toward=0\n", "m:2: current_at: speed=-1"},
        {"start\ncurrent_at t=10 speed=1 toward=0 known=3\n", "m:2: current_at: known=3"},
        {"start\ncurrent_depth z=10\n", "m:2: current_depth: scale= is required"},
        {"start\ncurrent_depth z=10 scale=1\ncurrent_depth z=5 scale=1\n",
         "m:3: current_depth: z=5 m must be deeper"},
        {"start\ncurrent_depth z=0 scale=1 known=1\ncurrent_depth z=5 scale=1\n",
         "m:3: current_depth: known=0, but"},
        {"start\ncurrent_depth z=-1 scale=1\n", "m:2: current_depth: z=-1 is above"},
        {"start\ncurrent_tide speed=0.1 toward=0\n", "m:2: current_tide: period= is required"},
        {"start\ncurrent_tide speed=0.1 toward=0 period=0\n", "m:2: current_tide: period=0"},
        {"start\ncurrent_jet x=0 y=0 heading=0 speed=1\n", "m:2: current_jet: width= is required"},
        {"start\ncurrent_jet x=0 y=0 heading=0 width=0 speed=1\n", "m:2: current_jet: width=0"},
        {"start\ncurrent_jet x=0 y=0 heading=0 width=9 speed=1 phase=3\n",
         "m:2: current_jet: phase= needs period="},
        {"start\ngps_fix seconds=-1\n", "m:2: gps_fix: seconds=-1 must be positive"},
        {"start\ngps_fix time=3\n", "m:2: gps_fix: unknown key 'time'"},
        {"start\nsurface\ngps_fix\n", "m:3: gps_fix: after surface"},
        {"start\ncurrent_jet x=0 y=0 heading=0 width=9 speed=1 wide\n",
         "m:2: current_jet: 'wide' is not key=value"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        gnc_mission m;
        gnc_error err;
        int rc = gnc_mission_parse(cases[i].text, strlen(cases[i].text), "m", &m, &err);
        if (rc == 0 || strncmp(err.msg, cases[i].want, strlen(cases[i].want)) != 0) {
            fprintf(stderr, "case %zu: got rc %d '%s', want '%s'\n", i, rc, rc ? err.msg : "",
                    cases[i].want);
            if (rc == 0)
                gnc_mission_free(&m);
            return 1;
        }
    }
    /* and the good ones parse, with their values in SI */
    const char *ok = "start\nsensor compass bias=1 white=0.5 walk=0.01 rate=20\n"
                     "sensor dvl range=100 water=0.02\nnavigation tan particles=50 interval=1\n"
                     "goto x=1 y=1 z=1\n";
    gnc_mission m;
    gnc_error err;
    ENSURE(gnc_mission_parse(ok, strlen(ok), "m", &m, &err) == 0);
    ENSURE(!m.sensors.perfect); /* a sensor line means noisy sensors */
    ENSURE_NEAR(m.sensors.m[GNC_SENSOR_COMPASS].bias, DYN_DEG, 1e-15);
    ENSURE_NEAR(m.sensors.m[GNC_SENSOR_COMPASS].rate, 20, 0);
    ENSURE_NEAR(m.sensors.m[GNC_SENSOR_DVL].range, 100, 0);
    ENSURE(m.nav == GNC_NAV_TAN && m.navcfg.particles == 50);
    gnc_mission_free(&m);
    return 0;
}

const test_case test_nav_cases[] = {
    {"rng", test_rng},
    {"depth_white_and_bias", test_depth_white_and_bias},
    {"compass_random_walk", test_compass_random_walk},
    {"rate_and_dropout", test_rate_and_dropout},
    {"dvl_lock_within_range", test_dvl_lock_within_range},
    {"gps_only_at_surface", test_gps_only_at_surface},
    {"current_field", test_current_field},
    {"current_field_in_dynamics", test_current_field_in_dynamics},
    {"dvl_filter_consistent", test_dvl_filter_consistent},
    {"dvl_heading_error_consistent", test_dvl_heading_error_consistent},
    {"tan_fixes_over_relief", test_tan_fixes_over_relief},
    {"tan_divergence_recovered", test_tan_divergence_recovered},
    {"gps_fix_at_surface", test_gps_fix_at_surface},
    {"nav_mission_errors", test_nav_mission_errors},
    {NULL, NULL},
};
