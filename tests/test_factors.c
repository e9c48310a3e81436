/* SPDX-License-Identifier: MIT
 * Mission factors (issue 12): obstacles solid to the contacts, the sonar's
 * geometry, each fault's effect, the replanner's detours and emergency
 * plans, and the mission items' errors (docs/autonomy.md, "Obstacles,
 * sonar, faults, replanner"; docs/constraints.md, "Obstacles"). */
#include "harness.h"
#include "harness_sim.h"

#include "dyn.h"
#include "gnc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static dyn_obstacle make(int shape, double x, double y, double z, double r, double hx,
                         double hy, double hz, double yaw_deg)
{
    dyn_obstacle o;
    memset(&o, 0, sizeof o);
    o.shape = shape;
    o.c[0] = x;
    o.c[1] = y;
    o.c[2] = z;
    o.radius = r;
    o.half[0] = hx;
    o.half[1] = hy;
    o.half[2] = hz;
    o.yaw = yaw_deg * DYN_DEG;
    o.material = DYN_MAT_ROCK;
    char why[200];
    if (dyn_obstacle_finish(&o, why, sizeof why) != 0) {
        fprintf(stderr, "obstacle: %s\n", why);
        exit(2);
    }
    return o;
}

/* ---- geometry ------------------------------------------------------------ */

static int test_obstacle_geometry(void)
{
    double n[3];
    const dyn_obstacle s = make(DYN_OBST_SPHERE, 10, 0, 5, 2, 0, 0, 0, 0);
    const double p1[3] = {10, 5, 5};
    ENSURE_NEAR(dyn_obstacle_distance(&s, p1, n), 3, 1e-12);
    ENSURE_NEAR(n[1], 1, 1e-12);
    const dyn_obstacle c = make(DYN_OBST_CYLINDER, 0, 0, 10, 3, 0, 0, 5, 0);
    const double p2[3] = {0, 4, 10}, p3[3] = {1, 0, 4}, p4[3] = {0, 2.5, 10};
    ENSURE_NEAR(dyn_obstacle_distance(&c, p2, n), 1, 1e-12);
    ENSURE_NEAR(n[1], 1, 1e-12);
    ENSURE_NEAR(dyn_obstacle_distance(&c, p3, n), 1, 1e-12); /* above its top at z = 5 */
    ENSURE_NEAR(n[2], -1, 1e-12);
    ENSURE_NEAR(dyn_obstacle_distance(&c, p4, n), -0.5, 1e-12); /* inside, nearest the side */
    /* A box 20 x 4 x 2 turned 90 deg: its length along east. */
    const dyn_obstacle b = make(DYN_OBST_BOX, 0, 0, 0, 0, 10, 2, 1, 90);
    const double p5[3] = {3, 0, 0}, p6[3] = {0, 11, 0}, p7[3] = {3, 11, 0};
    ENSURE_NEAR(dyn_obstacle_distance(&b, p5, n), 1, 1e-12);
    ENSURE_NEAR(n[0], 1, 1e-12);
    ENSURE_NEAR(dyn_obstacle_distance(&b, p6, n), 1, 1e-12);
    ENSURE_NEAR(n[1], 1, 1e-12);
    ENSURE_NEAR(dyn_obstacle_distance(&b, p7, n), sqrt(2.0), 1e-12); /* the corner */
    /* Rays. */
    const double o[3] = {0, 0, 5}, dx[3] = {1, 0, 0}, dy[3] = {0, 1, 0};
    ENSURE_NEAR(dyn_obstacle_ray(&s, o, dx, 100), 8, 1e-9);
    ENSURE(isinf(dyn_obstacle_ray(&s, o, dy, 100)));
    ENSURE(isinf(dyn_obstacle_ray(&s, o, dx, 7.9))); /* beyond tmax */
    const double oc[3] = {-10, 0, 10};
    ENSURE_NEAR(dyn_obstacle_ray(&c, oc, dx, 100), 7, 1e-9);
    const double ob[3] = {0, -20, 0};
    ENSURE_NEAR(dyn_obstacle_ray(&b, ob, dy, 100), 10, 1e-9);
    const double ob2[3] = {-20, 0, 0};
    ENSURE_NEAR(dyn_obstacle_ray(&b, ob2, dx, 100), 18, 1e-9);
    /* Too small, or soft, is refused. */
    dyn_obstacle bad = s;
    bad.radius = 0.1;
    char why[200];
    ENSURE(dyn_obstacle_finish(&bad, why, sizeof why) != 0);
    bad = s;
    bad.material = DYN_MAT_SILT;
    ENSURE(dyn_obstacle_finish(&bad, why, sizeof why) != 0);
    return 0;
}

/* ---- contacts: head-on at top speed ---------------------------------------- */

/* The deepest obstacle contact of state s. */
static double obstacle_depth(const dyn_env *env, const dyn_state *s)
{
    dyn_contact_set set;
    dyn_contacts_find(test_vehicle(), s, env, &set);
    double d = 0;
    for (int k = 0; k < set.kept; k++)
        if (set.c[k].feature == DYN_FEAT_OBSTACLE && set.c[k].depth > d)
            d = set.c[k].depth;
    return d;
}

/* Coast at the top speed head-on into an obstacle whose face is 1 m ahead
 * of the nose: the penetration stays within the solver's slop (rock 1 cm,
 * allowing 2 cm), the vehicle never gets past the obstacle's centre, and
 * the energy after the contact is below that before it. */
static int head_on(const dyn_obstacle *ob, double face_x, double dt, double *deepest)
{
    dyn_env env;
    memset(&env, 0, sizeof env);
    env.obstacles = ob;
    env.obstacle_count = 1;
    const dyn_vehicle *v = test_vehicle();
    const double nose = v->station_x[v->station_count - 1];
    dyn_state s = dyn_state_zero();
    s.pos[0] = face_x - 1.0 - nose;
    s.pos[1] = ob->c[1];
    s.pos[2] = ob->c[2];
    s.nu[0] = 1.885; /* the top speed at RPM_MAX */
    dyn_command cmd;
    memset(&cmd, 0, sizeof cmd);
    const double e0 = dyn_mechanical_energy(v, &s);
    int touched = 0;
    double e_before = e0;
    *deepest = 0;
    for (int n = 0; n < (int)lround(6.0 / dt); n++) {
        const double e_prev = dyn_mechanical_energy(v, &s);
        dyn_error err;
        if (dyn_step(v, &s, &cmd, &env, dt, DYN_RK4, NULL, NULL, NULL, &err) != DYN_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return -1;
        }
        const double d = obstacle_depth(&env, &s);
        if (d > 0 && !touched) {
            touched = 1;
            e_before = e_prev;
        }
        if (d > *deepest)
            *deepest = d;
        if (s.pos[0] + nose > ob->c[0]) {
            fprintf(stderr, "tunnelled: nose at %.3f past the centre %.3f\n", s.pos[0] + nose,
                    ob->c[0]);
            return -1;
        }
    }
    const double e_after = dyn_mechanical_energy(v, &s);
    if (!touched) {
        fprintf(stderr, "never touched\n");
        return -1;
    }
    if (!(e_after < e_before)) {
        fprintf(stderr, "energy gained: %.3f J before the contact, %.3f J after\n", e_before,
                e_after);
        return -1;
    }
    return 0;
}

static int test_obstacle_contacts_head_on(void)
{
    const dyn_obstacle shapes[3] = {
        make(DYN_OBST_SPHERE, 20, 0, 30, 1.0, 0, 0, 0, 0),       /* a mine */
        make(DYN_OBST_CYLINDER, 20, 0, 30, 1.0, 0, 0, 5, 0),     /* a pinnacle */
        make(DYN_OBST_BOX, 20, 0, 30, 0, 1.0, 6, 3, 30),         /* a wreck, turned */
    };
    const double dts[3] = {0.1, 0.05, 0.01};
    for (int k = 0; k < 3; k++) {
        const dyn_obstacle *o = &shapes[k];
        double face = o->c[0] - 1.0;
        if (o->shape == DYN_OBST_BOX) { /* where the centre line meets the face */
            const double p[3] = {o->c[0] - 5, 0, 30}, d[3] = {1, 0, 0};
            face = p[0] + dyn_obstacle_ray(o, p, d, 10);
        }
        for (int j = 0; j < 3; j++) {
            double deepest;
            if (head_on(o, face, dts[j], &deepest) != 0) {
                fprintf(stderr, "%s at dt %g\n", dyn_obstacle_shape_name((dyn_obstacle_shape)o->shape),
                        dts[j]);
                return 1;
            }
            printf("  %s dt %g: deepest %.4f m\n",
                   dyn_obstacle_shape_name((dyn_obstacle_shape)o->shape), dts[j], deepest);
            ENSURE(deepest <= 0.02);
        }
    }
    return 0;
}

/* A hull passing beside a mine smaller than the station spacing is held
 * by its half-station points, not slipped through between stations. */
static int test_obstacle_between_stations(void)
{
    const dyn_obstacle m = make(DYN_OBST_SPHERE, 0.265, 0.55, 20, 0.30, 0, 0, 0, 0);
    dyn_env env;
    memset(&env, 0, sizeof env);
    env.obstacles = &m;
    env.obstacle_count = 1;
    dyn_state s = dyn_state_zero();
    s.pos[2] = 20; /* the mine 0.02 m into the hull's side, half-way between two stations */
    ENSURE(obstacle_depth(&env, &s) > 0.01);
    return 0;
}

/* ---- the sonar ------------------------------------------------------------- */

static int scan_one(const dyn_obstacle *ob, int count, const dyn_env *base, gnc_sonar *so,
                    const dyn_state *s)
{
    dyn_env env = *base;
    env.obstacles = ob;
    env.obstacle_count = count;
    gnc_mission_factors f;
    gnc_factors_defaults(&f);
    memset(so, 0, sizeof *so);
    so->cfg = f.sonar;
    so->cfg.noise = so->cfg.noise_frac = 0;
    gnc_meas m;
    gnc_sense(s, &env, &m);
    gnc_nav nav;
    gnc_nav_init(&nav, GNC_NAV_TRUTH, s->pos, NULL);
    gnc_sonar_scan(so, test_vehicle(), s, &env, &nav, &m, 1, 0);
    return so->nearest;
}

static int test_sonar_geometry(void)
{
    const dyn_vehicle *v = test_vehicle();
    const double bow = v->station_x[v->station_count - 1];
    dyn_env open;
    memset(&open, 0, sizeof open);
    dyn_state s = dyn_state_zero();
    s.pos[2] = 30;
    dyn_state_set_euler(&s, 0, 0, 90 * DYN_DEG); /* heading east */
    gnc_sonar so;
    /* Dead ahead at 50 m from the bow: range 50 - r, bearing 0. */
    dyn_obstacle o = make(DYN_OBST_SPHERE, 0, bow + 50, 30, 2, 0, 0, 0, 0);
    int k = scan_one(&o, 1, &open, &so, &s);
    ENSURE(k >= 0);
    ENSURE_NEAR(so.r[k].range, 48, 1e-6);
    ENSURE_NEAR(so.r[k].bearing, 0, 1e-12);
    ENSURE_NEAR(so.r[k].elevation, 0, 1e-12);
    ENSURE_NEAR(so.r[k].point[1], bow + 48, 1e-6);
    ENSURE(so.r[k].source == 0);
    /* 4 beam spacings (60/14 deg each) to starboard at 60 m. */
    const double az = 4 * 60.0 / 14 * DYN_DEG;
    o = make(DYN_OBST_SPHERE, -60 * sin(az), bow + 60 * cos(az), 30, 1.5, 0, 0, 0, 0);
    k = scan_one(&o, 1, &open, &so, &s);
    ENSURE(k >= 0);
    ENSURE_NEAR(so.r[k].bearing, az, 1e-9); /* heading east, starboard is south (-x) */
    ENSURE_NEAR(so.r[k].range, 58.5, 1e-6);
    /* Outside the cone (45 deg off the bow), and beyond the range: none. */
    o = make(DYN_OBST_SPHERE, -60 * sin(45 * DYN_DEG), bow + 60 * cos(45 * DYN_DEG), 30, 1.5, 0,
             0, 0, 0);
    ENSURE(scan_one(&o, 1, &open, &so, &s) < 0);
    o = make(DYN_OBST_SPHERE, 0, bow + 103, 30, 2, 0, 0, 0, 0);
    ENSURE(scan_one(&o, 1, &open, &so, &s) < 0);
    /* Above the fan (15 deg up; its top row is 10 deg up): none. */
    o = make(DYN_OBST_SPHERE, 0, bow + 50 * cos(15 * DYN_DEG), 30 - 50 * sin(15 * DYN_DEG), 1,
             0, 0, 0, 0);
    ENSURE(scan_one(&o, 1, &open, &so, &s) < 0);
    /* The pool's north wall ahead: range to it along the bow. */
    dyn_env pool;
    dyn_env_world(&pool, v, 1, 1, NULL, NULL);
    dyn_state sp = dyn_state_zero();
    sp.pos[2] = 1.2;
    k = scan_one(NULL, 0, &pool, &so, &sp);
    ENSURE(k >= 0); /* the nearest: the lower row on the pool's floor */
    ENSURE_NEAR(so.r[k].range, (DYN_POOL_DEPTH_M - 1.2) / sin(10 * DYN_DEG), 1e-6);
    const int mid = 1 * so.cfg.beams + so.cfg.beams / 2; /* the middle row's middle beam */
    ENSURE(so.r[mid].hit && so.r[mid].source == -1);
    ENSURE_NEAR(so.r[mid].range, DYN_POOL_LENGTH_M / 2 - bow, 1e-9);
    /* Noise: seeded, the same seed the same ranges; its spread near its
     * sigma. */
    o = make(DYN_OBST_BOX, 0, bow + 40, 30, 0, 1, 20, 5, 90); /* a wall across the bow */
    dyn_env env = open;
    env.obstacles = &o;
    env.obstacle_count = 1;
    gnc_mission_factors f;
    gnc_factors_defaults(&f);
    gnc_meas m;
    gnc_sense(&s, &env, &m);
    gnc_nav nav;
    gnc_nav_init(&nav, GNC_NAV_TRUTH, s.pos, NULL);
    double sum = 0, sum2 = 0;
    int cnt = 0;
    gnc_sonar a, b;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    a.cfg = b.cfg = f.sonar;
    for (int scan = 0; scan < 40; scan++) {
        gnc_sonar_scan(&a, v, &s, &env, &nav, &m, 7, 0);
        gnc_sonar_scan(&b, v, &s, &env, &nav, &m, 7, 0);
        a.scans++;
        b.scans++;
        for (int i = 0; i < a.count; i++) {
            ENSURE(a.r[i].hit == b.r[i].hit && a.r[i].range == b.r[i].range);
            if (a.r[i].hit && fabs(a.r[i].bearing) < 1e-12 && fabs(a.r[i].elevation) < 1e-12) {
                sum += a.r[i].range - 39;
                sum2 += (a.r[i].range - 39) * (a.r[i].range - 39);
                cnt++;
            }
        }
    }
    ENSURE(cnt == 40);
    const double mean = sum / cnt, sd = sqrt(sum2 / cnt - mean * mean);
    const double sigma = f.sonar.noise + f.sonar.noise_frac * 39; /* 0.295 m */
    ENSURE(fabs(mean) < 3 * sigma / sqrt(cnt));
    ENSURE(sd > 0.6 * sigma && sd < 1.4 * sigma);
    return 0;
}

/* ---- flights ----------------------------------------------------------------- */

typedef struct flight {
    gnc_mission m;
    gnc_pilot p;
    dyn_state s;
    dyn_command cmd;
    dyn_env env;
    double dt, t;
    long n;
    int events;
    gnc_event ev[96];
    double deepest;     /* the deepest obstacle contact seen */
    double max_ez;      /* |true depth - reference| largest after settle_t */
    double settle_t;
} flight;

static int fly_start(flight *f, const char *text, double dt)
{
    gnc_mission_free(&f->m); /* the flight before (a zeroed one has none) */
    memset(f, 0, sizeof *f);
    gnc_error err;
    if (gnc_mission_parse(text, strlen(text), "t.mission", &f->m, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    dyn_env_world(&f->env, test_vehicle(), 1, 0, NULL, NULL); /* sea */
    f->env.obstacles = f->m.fx.obstacles;
    f->env.obstacle_count = f->m.fx.obstacle_count;
    f->dt = dt;
    if (gnc_pilot_init(&f->p, &f->m, test_vehicle(), &f->env, dt, 10, -1, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    gnc_pilot_set_seed(&f->p, 3);
    f->s = f->m.start;
    f->cmd = f->m.start_cmd;
    f->settle_t = INFINITY;
    return 0;
}

static int fly(flight *f, double seconds)
{
    const long until = f->n + lround(seconds / f->dt);
    while (f->n < until && f->p.phase != GNC_PHASE_DONE) {
        gnc_pilot_control(&f->p, (uint64_t)f->n, &f->s, &f->cmd);
        dyn_error derr;
        if (dyn_step(test_vehicle(), &f->s, &f->cmd, &f->env, f->dt, DYN_RK4, NULL, NULL, NULL,
                     &derr) != DYN_OK) {
            fprintf(stderr, "%s\n", derr.msg);
            return -1;
        }
        f->n++;
        f->t = (double)f->n * f->dt;
        if (f->env.obstacle_count) {
            const double d = obstacle_depth(&f->env, &f->s);
            if (d > f->deepest)
                f->deepest = d;
        }
        if (f->t > f->settle_t && fabs(f->s.pos[2] - f->p.ref.z) > f->max_ez)
            f->max_ez = fabs(f->s.pos[2] - f->p.ref.z);
        gnc_event e;
        while (gnc_pilot_next_event(&f->p, &e))
            if (f->events < 96)
                f->ev[f->events++] = e;
    }
    return 0;
}

static int count(const flight *f, const char *kind)
{
    int c = 0;
    for (int i = 0; i < f->events; i++)
        c += strcmp(f->ev[i].kind, kind) == 0;
    return c;
}

static const char *detail_of(const flight *f, const char *kind)
{
    for (int i = 0; i < f->events; i++)
        if (strcmp(f->ev[i].kind, kind) == 0)
            return f->ev[i].detail;
    return "";
}

#define BASE "start x=0 y=0 z=20 psi=0 u=1.5\nspeed 1.5\nnavigation truth\n"

/* Each fault's effect on what the vehicle does. */
static int test_fault_effects(void)
{
    static flight f;
    const dyn_vehicle *v = test_vehicle();
    /* A jammed rudder: held; the vehicle cannot steer: abort, surfacing. */
    ENSURE(fly_start(&f, BASE "fault kind=rudder_jam at=5 angle=8\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 4.9) == 0);
    ENSURE(!f.p.aborted && count(&f, "fault") == 0);
    ENSURE(fly(&f, 3) == 0);
    ENSURE_NEAR(f.cmd.act[DYN_ACT_RUDDER], 8 * DYN_DEG, 1e-12);
    ENSURE(f.p.aborted && f.p.phase == GNC_PHASE_ABORTING);
    ENSURE(count(&f, "fault") == 1 && count(&f, "abort") == 1 && count(&f, "replan") == 1);
    ENSURE(strstr(f.p.abort_reason, "rudder_jam") != NULL);
    /* A jammed bow plane: held, the stern planes fly on; no abort. */
    ENSURE(fly_start(&f, BASE "fault kind=bow_jam at=5 angle=-6\ngoto x=600 y=0 z=25\n", 0.05) == 0);
    f.settle_t = 200;
    ENSURE(fly(&f, 300) == 0);
    ENSURE_NEAR(f.cmd.act[DYN_ACT_BOW_PORT], -6 * DYN_DEG, 1e-12);
    ENSURE_NEAR(f.cmd.act[DYN_ACT_BOW_STBD], -6 * DYN_DEG, 1e-12);
    ENSURE(!f.p.aborted && count(&f, "fault") == 1);
    ENSURE(f.max_ez < 0.5);
    /* A jammed stern plane: held; the pilot slows (5 deg of jam pitch). */
    ENSURE(fly_start(&f, BASE "fault kind=stern_jam at=5 angle=4\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 10) == 0);
    ENSURE_NEAR(f.cmd.act[DYN_ACT_STERN], 4 * DYN_DEG, 1e-12);
    ENSURE(f.p.ap.stern_out && f.p.fx.u_fault > 0.5 && f.p.fx.u_fault < 1.5);
    ENSURE(f.p.ref.u <= f.p.fx.u_fault + 1e-12);
    /* The propeller lost: stopped, abort. */
    ENSURE(fly_start(&f, BASE "fault kind=prop_lost at=5\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 10) == 0);
    ENSURE(f.cmd.act[DYN_ACT_RPM] == 0 && f.p.aborted);
    /* Limited: at most the fraction, the legs slower. */
    ENSURE(fly_start(&f, BASE "fault kind=prop_limit at=5 fraction=0.5\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 120) == 0);
    ENSURE(f.cmd.act[DYN_ACT_RPM] <= 0.5 * v->act_max[DYN_ACT_RPM] + 1e-9);
    ENSURE(!f.p.aborted);
    ENSURE(f.s.nu[0] < 0.97 * 0.5 * v->act_max[DYN_ACT_RPM] * 0.012 * 2 * DYN_PI / 60 + 0.02);
    /* The depth gauge drifting: its bias grows by the rate, undetected. */
    ENSURE(fly_start(&f, BASE "fault kind=depth_drift at=10 rate=0.05\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 70) == 0);
    ENSURE_NEAR(f.p.meas.depth - f.s.pos[2], 0.05 * 60, 0.05);
    ENSURE(!f.p.aborted);
    /* ... so the autopilot holds the gauge at 20 m, the vehicle about 3 m up. */
    ENSURE_NEAR(f.s.pos[2], 17, 1.0);
    /* The gauge out: depth dead-reckoned (close to the truth), abort. */
    ENSURE(fly_start(&f, BASE "fault kind=depth_dropout at=5\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 40) == 0);
    ENSURE(f.p.aborted && (f.p.fx.sensor.dropout & GNC_DROP_DEPTH));
    ENSURE(fabs(f.p.meas.depth - f.s.pos[2]) < 1.0);
    /* The compass drifting: heading bias rate x time; the vehicle turns off. */
    ENSURE(fly_start(&f, BASE "fault kind=compass_drift at=10 rate=0.1\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 60) == 0);
    ENSURE_NEAR(f.p.fx.sensor.heading_bias, 0.1 * DYN_DEG * 50, 1e-3);
    double phi, th, psi;
    dyn_state_euler(&f.s, &phi, &th, &psi);
    ENSURE_NEAR(f.p.meas.psi - psi, 0.1 * DYN_DEG * 50, 1e-3); /* the gauge reads high */
    /* The compass out: heading from the gyro, abort. */
    ENSURE(fly_start(&f, BASE "fault kind=compass_dropout at=5\ngoto x=2000 y=0 z=20\n", 0.05) == 0);
    ENSURE(fly(&f, 30) == 0);
    ENSURE(f.p.aborted);
    dyn_state_euler(&f.s, &phi, &th, &psi);
    ENSURE(fabs(f.p.meas.psi - psi) < 2 * DYN_DEG);
    /* The sonar out: no returns; a when= condition on depth. */
    ENSURE(fly_start(&f, BASE "obstacle shape=sphere x=140 y=0 z=20 radius=2\n"
                               "fault kind=sonar_dropout when=x>50\ngoto x=600 y=0 z=20\n",
                     0.05) == 0);
    ENSURE(fly(&f, 31) == 0);
    ENSURE(f.p.fx.sonar.nearest >= 0 && count(&f, "fault") == 0);
    ENSURE(fly(&f, 30) == 0);
    ENSURE(count(&f, "fault") == 1);
    ENSURE(f.p.fx.sonar.count == 0 && f.p.fx.sonar.nearest < 0);
    ENSURE(f.s.pos[0] > 50);
    gnc_mission_free(&f.m);
    return 0;
}

/* The obstacle mission of examples/missions: every waypoint, a detour for
 * each obstacle on the legs, no contact. */
static int test_replan_detour(void)
{
    static flight f;
    ENSURE(fly_start(&f, BASE "radius 10\n"
                               "obstacle shape=sphere x=300 y=0 z=20 radius=1.5 name=mine\n"
                               "obstacle shape=box x=600 y=200 z=20 length=30 width=8 height=6 "
                               "heading=80 name=wreck\n"
                               "obstacle shape=cylinder x=150 y=400 z=22 radius=4 height=20\n"
                               "goto x=600 y=0 z=20\ngoto x=600 y=400 z=20\ngoto x=0 y=400 z=20\n",
                     0.05) == 0);
    ENSURE(fly(&f, 1500) == 0);
    printf("  waypoints %d, replans %d, deepest %.4f m, t %.0f s\n", count(&f, "waypoint_reached"),
           f.p.fx.replans, f.deepest, f.t);
    ENSURE(f.p.phase == GNC_PHASE_DONE && !f.p.aborted);
    ENSURE(count(&f, "waypoint_reached") == 3);
    ENSURE(f.deepest == 0 && count(&f, "collision") == 0);
    ENSURE(f.p.fx.replans >= 3);
    ENSURE(strstr(detail_of(&f, "replan"), "detour") != NULL);
    /* The same flight with the replanner off meets the mine. */
    ENSURE(fly_start(&f, BASE "avoid off\nobstacle shape=sphere x=300 y=0 z=20 radius=1.5\n"
                               "goto x=600 y=0 z=20\n",
                     0.05) == 0);
    ENSURE(fly(&f, 300) == 0);
    ENSURE(f.deepest > 0 && f.deepest <= 0.02 && f.p.fx.replans == 0);
    gnc_mission_free(&f.m);
    return 0;
}

/* The emergency plans: `emergency return` flies back to the start and
 * surfaces there; a fin lost at a depth change leaves depth to the bow
 * planes. */
static int test_replan_emergency(void)
{
    static flight f;
    ENSURE(fly_start(&f, BASE "emergency return\nfault kind=depth_dropout at=100\n"
                               "goto x=2000 y=0 z=20\n",
                     0.05) == 0);
    ENSURE(fly(&f, 600) == 0);
    ENSURE(f.p.phase == GNC_PHASE_DONE && f.p.aborted);
    ENSURE(strstr(detail_of(&f, "replan"), "return to the start") != NULL);
    ENSURE(count(&f, "surfaced") == 1);
    printf("  return: surfaced %.1f m from the start at t %.0f s\n", hypot(f.s.pos[0], f.s.pos[1]), f.t);
    ENSURE(hypot(f.s.pos[0], f.s.pos[1]) < 80); /* the radius, then the climb from 20 m */
    ENSURE(f.s.pos[2] < 1.5);
    /* The stern planes lost on a 20 -> 35 m change: the bow planes take it. */
    ENSURE(fly_start(&f, BASE "fault kind=stern_lost at=30\ngoto x=800 y=0 z=35\n", 0.05) == 0);
    f.settle_t = 300;
    ENSURE(fly(&f, 520) == 0);
    printf("  stern lost: depth error after 300 s at most %.2f m\n", f.max_ez);
    ENSURE(!f.p.aborted && f.max_ez < 2.0);
    ENSURE(count(&f, "waypoint_reached") == 1 || f.p.phase == GNC_PHASE_RUNNING);
    /* Jammed 5 deg nose up on a dive: it cannot hold the depth: aborts and
     * surfaces cleanly. */
    ENSURE(fly_start(&f, BASE "fault kind=stern_jam at=30 angle=-5\ngoto x=800 y=0 z=35\n", 0.05) == 0);
    ENSURE(fly(&f, 600) == 0);
    ENSURE(f.p.aborted && f.p.phase == GNC_PHASE_DONE && count(&f, "surfaced") == 1);
    ENSURE(strstr(f.p.abort_reason, "cannot hold its depth") != NULL);
    gnc_mission_free(&f.m);
    return 0;
}

/* Bad items: each rejected with its line. */
static int test_factor_errors(void)
{
    static const struct {
        const char *line, *want;
    } cases[] = {
        {"obstacle shape=cone x=1 y=2 z=3 radius=1", "t.mission:4: obstacle: shape='cone'"},
        {"obstacle shape=sphere x=1 y=2 z=3", "t.mission:4: obstacle: a sphere needs radius="},
        {"obstacle shape=sphere x=1 y=2 z=3 radius=0.1", "t.mission:4: obstacle: radius 0.1 m"},
        {"obstacle shape=sphere x=1 y=2 z=3 radius=1 height=2", "takes no height="},
        {"obstacle shape=box x=1 y=2 z=3 length=4 width=2", "a box needs height="},
        {"obstacle shape=box x=1 y=2 z=3 length=4 width=2 height=2 material=silt",
         "material='silt'"},
        {"obstacle shape=sphere y=2 z=3 radius=1", "obstacle: x= is required"},
        {"obstacle shape=sphere x=1 y=2 z=3 radius=1 colour=red", "unknown key 'colour'"},
        {"sonar beams=200 rows=1", "at most 128"},
        {"sonar beams=2.5", "beams=2.5: a whole number"},
        {"sonar range=-5", "range=-5 must be positive"},
        {"sonar width=200", "width=200: 0 to 180"},
        {"avoid clearance=1", "clearance=1: 2 to 200 m"},
        {"avoid maybe", "avoid: 'maybe' is not key=value"},
        {"fault kind=wing_lost at=3", "kind='wing_lost': unknown"},
        {"fault kind=stern_jam at=3", "stern_jam needs angle="},
        {"fault kind=stern_lost at=3 angle=2", "stern_lost takes no angle="},
        {"fault kind=prop_limit at=3", "prop_limit needs fraction="},
        {"fault kind=prop_limit at=3 fraction=1.5", "fraction=1.5: 0 to below 1"},
        {"fault kind=depth_drift at=3", "depth_drift needs rate="},
        {"fault kind=prop_lost", "give at=T"},
        {"fault kind=prop_lost at=3 when=depth>3", "give at=T"},
        {"fault kind=prop_lost when=pressure>3", "unknown quantity 'pressure'"},
        {"fault kind=prop_lost when=depth=3", "t.mission:4: fault: when='depth=3': expected"},
        {"fault kind=prop_lost when=depth>deep", "'deep' is not a finite number"},
        {"fault kind=prop_lost at=-1", "at=-1 must not be negative"},
        {"emergency dive", "emergency: 'dive': use surface or return"},
        {"emergency", "expected 'emergency surface'"},
        {"obstacles shape=sphere", "unknown item 'obstacles'"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[600];
        snprintf(text, sizeof text, "name e\nstart z=10 u=1.5\n# comment\n%s\ngoto x=100 y=0 z=10\n",
                 cases[i].line);
        gnc_mission m;
        gnc_error err;
        if (gnc_mission_parse(text, strlen(text), "t.mission", &m, &err) == 0) {
            fprintf(stderr, "accepted: %s\n", cases[i].line);
            gnc_mission_free(&m);
            return 1;
        }
        if (!strstr(err.msg, cases[i].want) || strncmp(err.msg, "t.mission:4: ", 13) != 0) {
            fprintf(stderr, "'%s': got '%s', want '%s'\n", cases[i].line, err.msg, cases[i].want);
            return 1;
        }
    }
    return 0;
}

const test_case test_factors_cases[] = {
    {"obstacle_geometry", test_obstacle_geometry},
    {"obstacle_contacts_head_on", test_obstacle_contacts_head_on},
    {"obstacle_between_stations", test_obstacle_between_stations},
    {"sonar_geometry", test_sonar_geometry},
    {"fault_effects", test_fault_effects},
    {"replan_detour", test_replan_detour},
    {"replan_emergency", test_replan_emergency},
    {"factor_errors", test_factor_errors},
    {NULL, NULL},
};
