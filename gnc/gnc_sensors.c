/* SPDX-License-Identifier: MIT
 * Sensors with noise (issue 12): depth (pressure), compass, roll and pitch,
 * gyros, a DVL (bottom track within its range, water track always, four
 * beam ranges), an altimeter and GPS at the surface. Each has the error
 * model of gnc.h's gnc_noise_model (turn-on bias, white noise, a random
 * walk of the bias, dropouts, an update rate) and its own random stream,
 * seeded from the run's seed and the vehicle, so that a run is the same bits
 * at any thread count. `sensors perfect` (the default) gives gnc_sense's
 * exact values. docs/autonomy.md ("Sensors") states the default models. */
#include "gnc.h"

#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------------
 * Random numbers: splitmix64 to seed, xoshiro256** to draw
 * ---------------------------------------------------------------------- */

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

void gnc_rng_seed(gnc_rng *r, uint64_t seed, uint64_t stream)
{
    uint64_t x = seed ^ (stream * 0xd1342543de82ef95ull + 0x2545f4914f6cdd1dull);
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
    r->spare = 0;
    r->has_spare = 0;
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t gnc_rng_next(gnc_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double gnc_rng_uniform(gnc_rng *r) { return (double)(gnc_rng_next(r) >> 11) * 0x1.0p-53; }

double gnc_rng_normal(gnc_rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    /* u1 in (0, 1]: log never sees 0. */
    const double u1 = 1.0 - gnc_rng_uniform(r), u2 = gnc_rng_uniform(r);
    const double rad = sqrt(-2.0 * log(u1)), a = 2.0 * DYN_PI * u2;
    r->spare = rad * sin(a);
    r->has_spare = 1;
    return rad * cos(a);
}

/* ------------------------------------------------------------------------
 * The models
 * ---------------------------------------------------------------------- */

static const char *const sensor_names[GNC_SENSOR_COUNT] = {
    "depth", "compass", "attitude", "gyro", "dvl", "altimeter", "gps"};

const char *gnc_sensor_name(gnc_sensor_id id)
{
    return id >= 0 && id < GNC_SENSOR_COUNT ? sensor_names[id] : "?";
}

gnc_sensor_id gnc_sensor_find(const char *name)
{
    for (int i = 0; i < GNC_SENSOR_COUNT; i++)
        if (strcmp(name, sensor_names[i]) == 0)
            return (gnc_sensor_id)i;
    return GNC_SENSOR_COUNT;
}

/* The defaults are a survey-class AUV's: a 0.01 %-of-full-scale pressure
 * sensor, a fluxgate compass, a 300 kHz DVL, a 200 kHz altimeter and a
 * single-frequency GPS (docs/autonomy.md has the table). */
void gnc_sensor_defaults(gnc_sensor_config *c)
{
    memset(c, 0, sizeof *c);
    c->perfect = 1;
    c->m[GNC_SENSOR_DEPTH] = (gnc_noise_model){.bias = 0.05, .white = 0.02, .rate = 10};
    c->m[GNC_SENSOR_COMPASS] = (gnc_noise_model){
        .bias = 0.5 * DYN_DEG, .white = 0.2 * DYN_DEG, .walk = 0.005 * DYN_DEG, .rate = 10};
    c->m[GNC_SENSOR_ATTITUDE] =
        (gnc_noise_model){.bias = 0.1 * DYN_DEG, .white = 0.05 * DYN_DEG, .rate = 10};
    c->m[GNC_SENSOR_GYRO] = (gnc_noise_model){
        .bias = 0.01 * DYN_DEG, .white = 0.02 * DYN_DEG, .walk = 0.001 * DYN_DEG, .rate = 10};
    c->m[GNC_SENSOR_DVL] = (gnc_noise_model){
        .white = 0.003, .scale = 0.002, .water = 0.01, .dropout = 0.02, .rate = 5, .range = 200};
    c->m[GNC_SENSOR_ALTIMETER] =
        (gnc_noise_model){.white = 0.1, .scale = 0.002, .dropout = 0.02, .rate = 5, .range = 150};
    c->m[GNC_SENSOR_GPS] = (gnc_noise_model){.white = 2.5, .dropout = 0.05, .rate = 1, .range = 0.5};
}

static int axes_of(gnc_sensor_id id)
{
    return id == GNC_SENSOR_GYRO || id == GNC_SENSOR_DVL ? 3 : id == GNC_SENSOR_ATTITUDE ||
                                                                    id == GNC_SENSOR_GPS
                                                                    ? 2
                                                                    : 1;
}

void gnc_sensors_init(gnc_sensors *z, const gnc_sensor_config *c, uint64_t seed, int vehicle)
{
    memset(z, 0, sizeof *z);
    z->cfg = *c;
    for (int i = 0; i < GNC_SENSOR_COUNT; i++) {
        gnc_sensor_state *st = &z->s[i];
        gnc_rng_seed(&st->rng, seed, (uint64_t)vehicle * 64u + (uint64_t)i + 1u);
        const gnc_noise_model *nm = &c->m[i];
        for (int a = 0; a < axes_of((gnc_sensor_id)i); a++)
            st->bias[a] = nm->bias * gnc_rng_normal(&st->rng);
        st->t_last = -1;
    }
}

/* A sample of sensor id is due at t (its rate; the first at once); the
 * bias walks over the time since the last. Returns 1 when a sample is taken
 * (not dropped). */
static int sample_due(gnc_sensors *z, gnc_sensor_id id, double t)
{
    gnc_sensor_state *st = &z->s[id];
    const gnc_noise_model *nm = &z->cfg.m[id];
    const double period = nm->rate > 0 ? 1.0 / nm->rate : 0.0;
    if (st->t_last >= 0 && t < st->t_last + period - 1e-9)
        return 0;
    const double gap = st->t_last >= 0 ? t - st->t_last : 0.0;
    st->t_last = t;
    if (nm->walk > 0 && gap > 0)
        for (int a = 0; a < axes_of(id); a++)
            st->bias[a] += nm->walk * sqrt(gap) * gnc_rng_normal(&st->rng);
    st->samples++;
    if (nm->dropout > 0 && gnc_rng_uniform(&st->rng) < nm->dropout) {
        st->dropped++;
        return 0;
    }
    return 1;
}

static double noisy(gnc_sensors *z, gnc_sensor_id id, int axis, double x)
{
    gnc_sensor_state *st = &z->s[id];
    const gnc_noise_model *nm = &z->cfg.m[id];
    double y = x + st->bias[axis] + nm->white * gnc_rng_normal(&st->rng);
    if (nm->scale > 0)
        y += nm->scale * fabs(x) * gnc_rng_normal(&st->rng);
    return y;
}

double gnc_floor_range(const dyn_env *env, const double pos[3], const double d[3],
                       double max_range, double r0, int iterations)
{
    if (!env || d[2] <= 0.05)
        return 0;
    double r = r0 > 0 ? r0 : 0;
    for (int k = 0; k < iterations; k++) {
        double depth = 0, n[3];
        int mat, have = 0;
        const double x = pos[0] + r * d[0], y = pos[1] + r * d[1];
        if (env->floor && env->floor(env->floor_ctx, x, y, &depth, n, &mat))
            have = 1;
        if (env->pool && (!have || env->pool_floor < depth)) {
            depth = env->pool_floor;
            have = 1;
        }
        if (!have)
            return 0;
        const double rn = (depth - pos[2]) / d[2];
        if (!(rn > 0))
            return 0;
        if (fabs(rn - r) < 0.005) {
            r = rn;
            break;
        }
        r = rn;
    }
    return r <= max_range ? r : 0;
}

/* The four DVL beams in body axes: Janus, 30 deg off the vertical, forward,
 * aft, port and starboard. */
static void beam_dir(int b, double d[3])
{
    static const double sa = 0.5, ca = 0.86602540378443865;
    static const double dirs[4][3] = {{sa, 0, ca}, {-sa, 0, ca}, {0, -sa, ca}, {0, sa, ca}};
    memcpy(d, dirs[b], 3 * sizeof(double));
}

static void rotate(double R[3][3], const double b[3], double w[3])
{
    for (int i = 0; i < 3; i++)
        w[i] = R[i][0] * b[0] + R[i][1] * b[1] + R[i][2] * b[2];
}

/* The exact values the sensors see that cost nothing to get: gnc_sense's,
 * the DVL's velocities (the true current from env) and the GPS position. */
static void exact(const gnc_sensors *z, const dyn_state *s, const dyn_env *env, double t_env,
                  gnc_meas *m)
{
    gnc_sense_known(s, env, z->floor_known, m);
    double cur[3] = {0, 0, 0}, cb[3];
    if (env)
        dyn_env_current_at(env, t_env, s->pos, cur);
    for (int i = 0; i < 3; i++) /* the current in body axes: R' c */
        cb[i] = m->R[0][i] * cur[0] + m->R[1][i] * cur[1] + m->R[2][i] * cur[2];
    for (int i = 0; i < 3; i++) {
        m->dvl_water[i] = s->nu[i];
        m->dvl_ground[i] = s->nu[i] + cb[i];
    }
    m->gps[0] = s->pos[0];
    m->gps[1] = s->pos[1];
}

/* The true slant ranges of the four beams (0 beyond range); bottom lock is
 * three or more. */
static int beam_ranges(const dyn_env *env, const dyn_state *s, double R[3][3],
                       double range, double out[4])
{
    int seen = 0;
    for (int b = 0; b < 4; b++) {
        double db[3], dw[3];
        beam_dir(b, db);
        rotate(R, db, dw);
        out[b] = gnc_floor_range(env, s->pos, dw, range, 0, 8);
        seen += out[b] > 0;
    }
    return seen >= 3;
}

static double altimeter_range(const dyn_env *env, const dyn_state *s, double R[3][3],
                              double range)
{
    const double dz[3] = {R[0][2], R[1][2], R[2][2]};
    return gnc_floor_range(env, s->pos, dz, range, 0, 8);
}

/* `sensors perfect`: gnc_sense's exact values at every update (what the
 * autopilot reads, as before issue 12), the DVL's and the altimeter's
 * ranges exact at their rates, GPS at the surface. */
static void sample_perfect(gnc_sensors *z, double t, double t_env, const dyn_state *s,
                           const dyn_env *env, gnc_meas *m)
{
    gnc_meas *h = &z->held;
    const gnc_sensor_config *c = &z->cfg;
    double beams[4], alt = h->alt_range;
    int lock = h->dvl_bottom;
    memcpy(beams, h->dvl_beam, sizeof beams);
    exact(z, s, env, t_env, h);
    unsigned fresh = (1u << GNC_SENSOR_DEPTH) | (1u << GNC_SENSOR_COMPASS) |
                     (1u << GNC_SENSOR_ATTITUDE) | (1u << GNC_SENSOR_GYRO);
    if (sample_due(z, GNC_SENSOR_DVL, t)) {
        lock = beam_ranges(env, s, h->R, c->m[GNC_SENSOR_DVL].range, beams);
        fresh |= 1u << GNC_SENSOR_DVL;
    }
    if (sample_due(z, GNC_SENSOR_ALTIMETER, t)) {
        alt = altimeter_range(env, s, h->R, c->m[GNC_SENSOR_ALTIMETER].range);
        fresh |= 1u << GNC_SENSOR_ALTIMETER;
    }
    h->dvl_bottom = lock;
    memcpy(h->dvl_beam, beams, sizeof beams);
    h->alt_range = alt;
    h->gps_valid = env && env->surface && s->pos[2] < c->m[GNC_SENSOR_GPS].range;
    if (h->gps_valid && sample_due(z, GNC_SENSOR_GPS, t))
        fresh |= 1u << GNC_SENSOR_GPS;
    h->t = t;
    h->fresh = fresh;
    *m = *h;
}

void gnc_sensors_sample(gnc_sensors *z, double t, double t_env, const dyn_state *s,
                        const dyn_env *env, gnc_meas *m)
{
    if (z->cfg.perfect) {
        sample_perfect(z, t, t_env, s, env, m);
        return;
    }
    gnc_meas x;
    exact(z, s, env, t_env, &x);
    gnc_meas *h = &z->held;
    if (!z->started) {
        *h = x; /* until the first good samples: the truth at the start */
        h->gps_valid = 0;
        h->dvl_bottom = 0;
        h->alt_range = 0;
        h->has_altitude = 0;
        z->started = 1;
    }
    unsigned fresh = 0;
    const gnc_sensor_config *c = &z->cfg;
    if (sample_due(z, GNC_SENSOR_DEPTH, t)) {
        h->depth = noisy(z, GNC_SENSOR_DEPTH, 0, x.depth);
        fresh |= 1u << GNC_SENSOR_DEPTH;
    }
    if (sample_due(z, GNC_SENSOR_COMPASS, t)) {
        h->psi = remainder(noisy(z, GNC_SENSOR_COMPASS, 0, x.psi), 2 * DYN_PI);
        fresh |= 1u << GNC_SENSOR_COMPASS;
    }
    if (sample_due(z, GNC_SENSOR_ATTITUDE, t)) {
        h->phi = noisy(z, GNC_SENSOR_ATTITUDE, 0, x.phi);
        h->theta = noisy(z, GNC_SENSOR_ATTITUDE, 1, x.theta);
        fresh |= 1u << GNC_SENSOR_ATTITUDE;
    }
    if (sample_due(z, GNC_SENSOR_GYRO, t)) {
        for (int a = 0; a < 3; a++)
            h->nu[3 + a] = noisy(z, GNC_SENSOR_GYRO, a, x.nu[3 + a]);
        fresh |= 1u << GNC_SENSOR_GYRO;
    }
    const gnc_noise_model *dv = &c->m[GNC_SENSOR_DVL];
    if (sample_due(z, GNC_SENSOR_DVL, t)) {
        gnc_sensor_state *st = &z->s[GNC_SENSOR_DVL];
        double beams[4];
        h->dvl_bottom = beam_ranges(env, s, x.R, dv->range, beams);
        for (int b = 0; b < 4; b++)
            h->dvl_beam[b] =
                beams[b] > 0 ? beams[b] + (dv->scale * beams[b] + 0.05) * gnc_rng_normal(&st->rng)
                             : 0;
        for (int a = 0; a < 3; a++) {
            h->dvl_ground[a] = h->dvl_bottom ? noisy(z, GNC_SENSOR_DVL, a, x.dvl_ground[a]) : 0;
            h->dvl_water[a] = x.dvl_water[a] + st->bias[a] + dv->water * gnc_rng_normal(&st->rng);
            h->nu[a] = h->dvl_water[a]; /* the speed through the water the autopilot flies on */
        }
        fresh |= 1u << GNC_SENSOR_DVL;
    }
    const gnc_noise_model *am = &c->m[GNC_SENSOR_ALTIMETER];
    if (sample_due(z, GNC_SENSOR_ALTIMETER, t)) {
        const double r = altimeter_range(env, s, x.R, am->range);
        h->alt_range = r > 0 ? noisy(z, GNC_SENSOR_ALTIMETER, 0, r) : 0;
        fresh |= 1u << GNC_SENSOR_ALTIMETER;
    }
    const gnc_noise_model *gm = &c->m[GNC_SENSOR_GPS];
    const int gps_up = env && env->surface && s->pos[2] < gm->range;
    if (!gps_up) {
        h->gps_valid = 0;
    } else if (sample_due(z, GNC_SENSOR_GPS, t)) {
        h->gps[0] = noisy(z, GNC_SENSOR_GPS, 0, x.gps[0]);
        h->gps[1] = noisy(z, GNC_SENSOR_GPS, 1, x.gps[1]);
        h->gps_valid = 1;
        fresh |= 1u << GNC_SENSOR_GPS;
    }
    /* Derived: the rotation of the measured attitude, and the altitude the
     * altimeter's slant range gives (its vertical component). */
    dyn_state att = dyn_state_zero();
    dyn_state_set_euler(&att, h->phi, h->theta, h->psi);
    dyn_state_rotation(&att, h->R);
    h->has_altitude = h->alt_range > 0;
    h->altitude = h->alt_range * h->R[2][2];
    h->t = t;
    h->fresh = fresh;
    *m = *h;
}
