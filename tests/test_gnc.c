/* SPDX-License-Identifier: MIT
 * Tests of gnc/: the autopilot's design and step responses, the guidance
 * (drift compensation, a leg's capture, time on top, altitude legs over a
 * rising floor), the navigator, the mission parser's errors, and a fleet
 * flying missions bit-identically in every engine mode. */
#include "harness.h"
#include "harness_sim.h"

#include "eng.h"
#include "gnc.h"

#include <stdlib.h>
#include <string.h>

/* det(A - b k' - lambda I) for a 3x3 loop. */
static double char_poly(const gnc_smc_loop *l, double lam)
{
    double M[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[i][j] = l->A[i][j] - l->b[i] * l->k[j] - (i == j ? lam : 0);
    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
           M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
}

static int loop_ok(const gnc_smc_loop *l)
{
    for (int i = 0; i < 3; i++)
        ENSURE(fabs(char_poly(l, l->poles[i])) < 1e-9);
    /* s' (A - b k') = 0 and s . b = 1 */
    for (int j = 0; j < 3; j++) {
        double x = 0;
        for (int i = 0; i < 3; i++)
            x += l->s[i] * (l->A[i][j] - l->b[i] * l->k[j]);
        ENSURE(fabs(x) < 1e-9 * (1 + fabs(l->s[0]) + fabs(l->s[1]) + fabs(l->s[2])));
    }
    ENSURE_NEAR(l->s[0] * l->b[0] + l->s[1] * l->b[1] + l->s[2] * l->b[2], 1.0, 1e-12);
    ENSURE(l->poles[1] < 0 && l->poles[2] < 0);
    return 0;
}

static int test_design_poles_and_surfaces(void)
{
    gnc_design d;
    gnc_error err;
    ENSURE(gnc_design_make(test_vehicle(), 1.5, &d, &err) == 0);
    ENSURE(loop_ok(&d.steer) == 0);
    ENSURE(loop_ok(&d.dive) == 0);
    /* +rudder turns to port: the steady turn rate per rudder is negative. */
    ENSURE(d.nomoto_K < 0 && d.nomoto_T > 0);
    ENSURE(d.u_max > 1.88 && d.u_max < 1.89);
    /* The design follows the speed and the vehicle: twice the rudder
     * coefficient, a different gain. */
    gnc_design d2, d3;
    ENSURE(gnc_design_make(test_vehicle(), 1.8, &d2, &err) == 0);
    ENSURE(fabs(d2.steer.k[1] - d.steer.k[1]) > 1e-3);
    dyn_vehicle v2 = *test_vehicle();
    dyn_error derr;
    ENSURE(dyn_vehicle_set(&v2, "Ndr", 2 * v2.p[DYN_P_Ndr], &derr) == 0);
    ENSURE(gnc_design_make(&v2, 1.5, &d3, &err) == 0);
    ENSURE(fabs(d3.steer.k[1] - d.steer.k[1]) > 1e-3);
    ENSURE(loop_ok(&d3.steer) == 0);
    /* No rudder: no design, a clear message. */
    ENSURE(dyn_vehicle_set(&v2, "Ndr", 0, &derr) == 0);
    ENSURE(dyn_vehicle_set(&v2, "Ydr", 0, &derr) == 0);
    ENSURE(gnc_design_make(&v2, 1.5, &d3, &err) != 0);
    ENSURE(strstr(err.msg, "steering") != NULL);
    return 0;
}

static int test_heading_step_smc(void)
{
    gnc_response r;
    gnc_error err;
    ENSURE(gnc_step_response(test_vehicle(), GNC_LAW_SMC, GNC_RESPONSE_HEADING, 1.5, 90 * DYN_DEG,
                             120, &r, &err) == 0);
    ENSURE(r.overshoot < 5.0);      /* small overshoot */
    ENSURE(r.reversals <= 3);       /* no chatter: the rudder turns back at most a few times */
    ENSURE(r.settle_s > 10 && r.settle_s < 60);
    ENSURE(fabs(r.final_err) < 0.2 * DYN_DEG);
    ENSURE(r.fin_max <= test_vehicle()->act_max[DYN_ACT_RUDDER] + 1e-12);
    ENSURE(r.fin_travel < 4 * test_vehicle()->act_max[DYN_ACT_RUDDER]);
    return 0;
}

static int test_depth_step_smc(void)
{
    gnc_response r;
    gnc_error err;
    ENSURE(gnc_step_response(test_vehicle(), GNC_LAW_SMC, GNC_RESPONSE_DEPTH, 1.5, 10, 120, &r,
                             &err) == 0);
    ENSURE(r.overshoot < 5.0);
    ENSURE(r.reversals <= 3);
    ENSURE(r.bow_reversals <= 5);
    ENSURE(r.settle_s > 10 && r.settle_s < 70);
    ENSURE(fabs(r.final_err) < 0.05);
    ENSURE(r.fin_travel < 4 * test_vehicle()->act_max[DYN_ACT_STERN]);
    /* And upward. */
    ENSURE(gnc_step_response(test_vehicle(), GNC_LAW_SMC, GNC_RESPONSE_DEPTH, 1.5, -10, 120, &r,
                             &err) == 0);
    ENSURE(r.overshoot < 5.0 && r.reversals <= 3 && fabs(r.final_err) < 0.05);
    return 0;
}

static int test_steps_pid(void)
{
    gnc_response h, z;
    gnc_error err;
    ENSURE(gnc_step_response(test_vehicle(), GNC_LAW_PID, GNC_RESPONSE_HEADING, 1.5, 90 * DYN_DEG,
                             150, &h, &err) == 0);
    ENSURE(h.overshoot < 15.0 && fabs(h.final_err) < 1.0 * DYN_DEG && h.reversals <= 6);
    ENSURE(gnc_step_response(test_vehicle(), GNC_LAW_PID, GNC_RESPONSE_DEPTH, 1.5, 10, 150, &z,
                             &err) == 0);
    ENSURE(z.overshoot < 15.0 && fabs(z.final_err) < 0.2 && z.reversals <= 6);
    return 0;
}

/* ------------------------------------------------------------------------
 * Missions flown by a pilot on a plain dyn_step loop
 * ---------------------------------------------------------------------- */

typedef struct flight {
    gnc_mission m;
    gnc_pilot p;
    dyn_state s;
    dyn_command cmd;
    dyn_env env;
    double t;
    long n;
    /* what the test looks at */
    double max_xte_after, xte_after_t, max_nav_err, min_alt;
    int events_seen;
    gnc_event ev[64];
} flight;

static int flight_start(flight *f, const char *text, const dyn_env *env)
{
    memset(f, 0, sizeof *f);
    gnc_error err;
    if (gnc_mission_parse(text, strlen(text), "test.mission", &f->m, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    if (env)
        f->env = *env;
    memcpy(f->env.current, f->m.current, sizeof f->env.current);
    if (gnc_pilot_init(&f->p, &f->m, test_vehicle(), &f->env, 0.01, 10, -1, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    f->s = f->m.start;
    f->cmd = f->m.start_cmd;
    f->min_alt = INFINITY;
    f->xte_after_t = INFINITY;
    return 0;
}

/* Fly until done or `seconds`; returns 0, -1 on a blow-up. */
static int flight_run(flight *f, double seconds)
{
    const long until = f->n + lround(seconds / 0.01);
    while (f->n < until && f->p.phase != GNC_PHASE_DONE) {
        gnc_pilot_control(&f->p, (uint64_t)f->n, &f->s, &f->cmd);
        dyn_error derr;
        if (dyn_step(test_vehicle(), &f->s, &f->cmd, &f->env, 0.01, DYN_RK4, NULL, NULL, NULL,
                     &derr) != DYN_OK) {
            fprintf(stderr, "%s\n", derr.msg);
            return -1;
        }
        f->n++;
        f->t = (double)f->n * 0.01;
        gnc_event e;
        while (gnc_pilot_next_event(&f->p, &e))
            if (f->events_seen < 64)
                f->ev[f->events_seen++] = e;
        gnc_report r;
        gnc_pilot_report(&f->p, &f->s, &r);
        if (f->t >= f->xte_after_t && fabs(r.xte) > f->max_xte_after)
            f->max_xte_after = fabs(r.xte);
        double ne = hypot(r.nav[0] - f->s.pos[0], r.nav[1] - f->s.pos[1]);
        if (ne > f->max_nav_err)
            f->max_nav_err = ne;
        if (r.has_altitude && r.altitude < f->min_alt)
            f->min_alt = r.altitude;
    }
    return 0;
}

static const gnc_event *find_event(const flight *f, const char *kind)
{
    for (int i = 0; i < f->events_seen; i++)
        if (strcmp(f->ev[i].kind, kind) == 0)
            return &f->ev[i];
    return NULL;
}

static int test_drift_compensation(void)
{
    /* A steady 0.3 m/s cross-current on a straight leg: the integral
     * line-of-sight law leaves no steady cross-track error. */
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "current speed=0.3 toward=90\n"
                        "navigation truth\n"
                        "goto x=2000 y=0 z=20\n",
                        NULL) == 0);
    f.xte_after_t = 250;
    ENSURE(flight_run(&f, 1000) == 0);
    ENSURE(f.max_xte_after < 1.0);
    gnc_report r;
    gnc_pilot_report(&f.p, &f.s, &r);
    ENSURE(fabs(r.xte) < 0.1);
    /* The vehicle crabs into the current: heading about asin(0.3 / 1.5) west of north. */
    double psi;
    dyn_state_euler(&f.s, NULL, NULL, &psi);
    ENSURE_NEAR(psi, -asin(0.3 / 1.5), 2 * DYN_DEG);
    /* Without the integral (gain 0) the same current leaves an offset. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "current speed=0.3 toward=90\n"
                        "navigation truth\n"
                        "goto x=2000 y=0 z=20\n",
                        NULL) == 0);
    g.p.ilos_gain = 0;
    g.xte_after_t = 400;
    ENSURE(flight_run(&g, 800) == 0);
    gnc_pilot_report(&g.p, &g.s, &r);
    ENSURE(fabs(r.xte) > 3.0);
    return 0;
}

static int test_dead_reckoning(void)
{
    /* The current unknown to the navigator: the estimate drifts with it
     * (0.3 m/s x t) and the vehicle, steering on the estimate, drifts too. */
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "current speed=0.3 toward=90\n"
                        "goto x=1500 y=0 z=20\n",
                        NULL) == 0);
    ENSURE(f.p.nav.mode == GNC_NAV_DEAD_RECKONING);
    ENSURE(flight_run(&f, 600) == 0);
    const double ne = hypot(f.p.nav.pos[0] - f.s.pos[0], f.p.nav.pos[1] - f.s.pos[1]);
    ENSURE(fabs(ne - 0.3 * 600) < 10);
    ENSURE(f.p.nav.var_xy > 50);
    /* Known, the dead reckoning follows the truth. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "current speed=0.3 toward=90 known=1\n"
                        "goto x=1500 y=0 z=20\n",
                        NULL) == 0);
    ENSURE(flight_run(&g, 600) == 0);
    ENSURE(g.max_nav_err < 1.0);
    /* A fix pulls the estimate in and shrinks its variance. */
    gnc_nav n = f.p.nav;
    const double v0 = n.var_xy, x0 = n.pos[0];
    gnc_nav_fix(&n, f.s.pos[0], f.s.pos[1], 1.0);
    ENSURE(n.var_xy < v0 && n.var_xy < 1.0);
    ENSURE(hypot(n.pos[0] - f.s.pos[0], n.pos[1] - f.s.pos[1]) < 0.05 * ne);
    ENSURE(n.pos[0] != x0 || ne == 0);
    return 0;
}

static int test_leg_capture(void)
{
    /* 60 m to starboard of a leg: captured without circling, settled. */
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=60 z=20 u=1.5\n"
                        "navigation truth\n"
                        "goto x=-1 y=0 z=20\n"
                        "goto x=1500 y=0 z=20\n",
                        NULL) == 0);
    /* the first goto is 60 m away abeam: reached, then the long leg from it */
    f.xte_after_t = 200;
    ENSURE(flight_run(&f, 700) == 0);
    ENSURE(f.max_xte_after < 1.0);
    const gnc_event *e = find_event(&f, "waypoint_reached");
    ENSURE(e && e->leg == 3);
    /* A leg begun off its line: no overshoot beyond a tenth of the offset. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=50 z=20 u=1.5\n"
                        "navigation truth\n"
                        "goto x=1500 y=0 z=20\n",
                        NULL) == 0);
    double worst_neg = 0;
    for (int k = 0; k < 80; k++) {
        ENSURE(flight_run(&g, 5) == 0);
        gnc_report r;
        gnc_pilot_report(&g.p, &g.s, &r);
        if (r.xte < worst_neg)
            worst_neg = r.xte;
    }
    gnc_report r;
    gnc_pilot_report(&g.p, &g.s, &r);
    ENSURE(fabs(r.xte) < 1.0);
    ENSURE(worst_neg > -5.0);
    return 0;
}

static int test_time_on_top(void)
{
    /* 900 m in 700 s: 1.29 m/s, arriving on time. */
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "navigation truth\n"
                        "goto x=900 y=0 z=20 time=700\n",
                        NULL) == 0);
    ENSURE(flight_run(&f, 900) == 0);
    const gnc_event *e = find_event(&f, "waypoint_reached");
    ENSURE(e != NULL);
    /* reached at the acceptance radius, 10 m short: ~8 s early at 1.29 m/s */
    ENSURE(e->t > 680 && e->t < 705);
    ENSURE(find_event(&f, "time_on_top") == NULL);
    /* 900 m in 300 s needs 3 m/s: a clear event, flown at the top speed. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "navigation truth\n"
                        "goto x=900 y=0 z=20 time=300\n",
                        NULL) == 0);
    ENSURE(flight_run(&g, 700) == 0);
    e = find_event(&g, "time_on_top");
    ENSURE(e && e->leg == 3 && strstr(e->detail, "cannot arrive at 300 s") != NULL);
    e = find_event(&g, "waypoint_reached");
    ENSURE(e && e->t < 900 / 1.75);
    return 0;
}

/* A floor rising to the east: 100 m deep at y = 0, 1 m shallower every 10 m. */
static int sloping_floor(void *ctx, double x, double y, double *depth, double normal[3],
                         int *material)
{
    (void)ctx;
    (void)x;
    *depth = 100 - 0.1 * y;
    const double k = 1 / sqrt(1 + 0.01);
    normal[0] = 0;
    normal[1] = 0.1 * k;
    normal[2] = -k;
    *material = DYN_MAT_SAND;
    return 1;
}

static int test_altitude_and_limits(void)
{
    dyn_env env;
    memset(&env, 0, sizeof env);
    env.surface = 1;
    env.freeboard = dyn_vehicle_freeboard(test_vehicle());
    env.floor = sloping_floor;
    /* An altitude leg up the slope: never below min_altitude, about the
     * asked altitude once there. */
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=0 z=60 psi=90 u=1.5\n"
                        "navigation truth\n"
                        "limits min_altitude=5\n"
                        "goto x=0 y=800 altitude=15\n",
                        &env) == 0);
    ENSURE(flight_run(&f, 800) == 0);
    ENSURE(f.p.phase == GNC_PHASE_DONE && !f.p.aborted);
    ENSURE(f.min_alt > 5.0);
    gnc_report r;
    gnc_pilot_report(&f.p, &f.s, &r);
    ENSURE(fabs(r.altitude - 15) < 3.0);
    /* At a fixed depth into the rising floor: the limit trips, the vehicle
     * surfaces, the mission is aborted. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=0 z=60 psi=90 u=1.5\n"
                        "navigation truth\n"
                        "limits min_altitude=5\n"
                        "goto x=0 y=800 z=60\n"
                        "surface\n",
                        &env) == 0);
    ENSURE(flight_run(&g, 900) == 0);
    ENSURE(g.p.phase == GNC_PHASE_DONE && g.p.aborted);
    const gnc_event *e = find_event(&g, "limit_tripped");
    ENSURE(e && e->leg == 4 && strstr(e->detail, "min_altitude") != NULL);
    ENSURE(find_event(&g, "abort") && find_event(&g, "surfaced"));
    ENSURE(g.s.pos[2] < 1.5);
    ENSURE(g.min_alt > 3.0); /* it pulled up in time */
    /* max_time */
    static flight h;
    ENSURE(flight_start(&h,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "limits max_time=30\n"
                        "goto x=900 y=0 z=20\n",
                        NULL) == 0);
    ENSURE(flight_run(&h, 300) == 0);
    ENSURE(h.p.aborted && strstr(h.p.abort_reason, "max_time") != NULL);
    return 0;
}

static int test_zero_order_hold(void)
{
    static flight f;
    ENSURE(flight_start(&f, "start x=0 y=0 z=20 u=1.5\ngoto x=0 y=300 z=25\n", NULL) == 0);
    ENSURE(f.p.every == 10);
    dyn_command prev = f.cmd;
    for (long n = 0; n < 200; n++) {
        gnc_pilot_control(&f.p, (uint64_t)n, &f.s, &f.cmd);
        if (n % 10 != 0)
            ENSURE(memcmp(&prev, &f.cmd, sizeof prev) == 0);
        prev = f.cmd;
        dyn_step(test_vehicle(), &f.s, &f.cmd, &f.env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL);
    }
    ENSURE(f.p.updates == 20);
    /* the fins and propeller within their limits */
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        ENSURE(fabs(f.cmd.act[a]) <= test_vehicle()->act_max[a] + 1e-12);
    return 0;
}

static int test_loiter_and_survey(void)
{
    static flight f;
    ENSURE(flight_start(&f,
                        "start x=0 y=0 z=20 u=1.5\n"
                        "navigation truth\n"
                        "survey x=100 y=0 length=200 width=100 spacing=50 heading=0 z=20\n"
                        "loiter seconds=200 radius=40\n"
                        "surface\n",
                        NULL) == 0);
    /* 3 lines: the corner, then 3 lines of 2 ends, plus loiter and surface */
    ENSURE(f.m.step_count == 6 + 2);
    ENSURE_NEAR(f.m.steps[1].x1, 300, 1e-9);
    ENSURE_NEAR(f.m.steps[2].y1, 50, 1e-9); /* the next line to starboard (east) */
    ENSURE(flight_run(&f, 2000) == 0);
    ENSURE(f.p.phase == GNC_PHASE_DONE && !f.p.aborted);
    int reached = 0;
    for (int i = 0; i < f.events_seen; i++)
        reached += strcmp(f.ev[i].kind, "waypoint_reached") == 0;
    ENSURE(reached == 7);
    /* During the loiter's last 100 s the vehicle is on its circle. */
    static flight g;
    ENSURE(flight_start(&g,
                        "start x=0 y=0 z=20 u=1.5\nnavigation truth\nloiter seconds=400 radius=40\n",
                        NULL) == 0);
    ENSURE(flight_run(&g, 300) == 0);
    double worst = 0;
    for (int k = 0; k < 20; k++) {
        ENSURE(flight_run(&g, 5) == 0);
        worst = fmax(worst, fabs(hypot(g.s.pos[0], g.s.pos[1]) - 40));
    }
    ENSURE(worst < 3.0);
    return 0;
}

/* ------------------------------------------------------------------------
 * The parser: every malformed line, file:line: message
 * ---------------------------------------------------------------------- */

static int test_mission_errors(void)
{
    static const struct {
        const char *text;
        const char *want; /* the whole prefix "m:LINE: " and a phrase */
    } cases[] = {
        {"goto x=1 y=1 z=1\n", "m:1: goto: the mission must begin with a start line"},
        {"name a\n# c\n\n", "m:3: no start line"},
        {"start x=0\n", "m:1: nothing to fly"},
        {"start x=0\nstart x=1\n", "m:2: start: given twice"},
        {"start x=0 yy=1\n", "m:1: start: unknown key 'yy'"},
        {"start x=0 x=1\n", "m:1: start: x given twice"},
        {"start x=abc\n", "m:1: start: x='abc' is not a finite number"},
        {"start x=nan\n", "m:1: start: x='nan' is not a finite number"},
        {"start x\n", "m:1: start: 'x' is not key=value"},
        {"start bow=1 bow_port=2\n", "m:1: start: bow= sets both"},
        {"start\nfly x=1\n", "m:2: unknown item 'fly'"},
        {"start\ngoto x=1 y=2\n", "m:2: goto: z= (depth) or altitude="},
        {"start\ngoto x=1 z=2\n", "m:2: goto: y= is required"},
        {"start\ngoto x=1 y=2 z=3 altitude=4\n", "m:2: goto: give z= or altitude=, not both"},
        {"start\ngoto x=1 y=2 z=-3\n", "m:2: goto: z=-3 is above the surface"},
        {"start\ngoto x=1 y=2 altitude=0\n", "m:2: goto: altitude=0 must be positive"},
        {"start\ngoto x=1 y=2 z=3 speed=-1\n", "m:2: goto: speed=-1 must be positive"},
        {"start\ngoto x=1 y=2 z=3 time=0\n", "m:2: goto: time=0 must be positive"},
        {"start\ngoto x=1 y=2 z=3 depth=4\n", "m:2: goto: unknown key 'depth'"},
        {"start\nspeed\n", "m:2: speed: expected 'speed VALUE'"},
        {"start\nspeed 1 2\n", "m:2: speed: expected 'speed VALUE'"},
        {"start\nspeed fast\n", "m:2: speed: 'fast' is not a finite number"},
        {"start\nspeed 0\n", "m:2: speed: the value=0 must be positive"},
        {"start\nradius -5\n", "m:2: radius: the value=-5 must be positive"},
        {"start\nlimits\n", "m:2: limits: name at least one"},
        {"start\nlimits max_depth=0\n", "m:2: limits: max_depth=0 must be positive"},
        {"start\nlimits min_alt=3\n", "m:2: limits: unknown key 'min_alt'"},
        {"start\ncurrent speed=0.3\n", "m:2: current: toward= is required"},
        {"start\ncurrent speed=-1 toward=3\n", "m:2: current: speed=-1 must not be negative"},
        {"start\ncurrent speed=1 toward=3 known=2\n", "m:2: current: known=2: use 0 or 1"},
        {"start\ncurrent speed=1 toward=3\ncurrent speed=1 toward=3\n",
         "m:3: current: given twice"},
        {"start\nsurvey x=0 y=0 length=10 width=10 spacing=5 z=3\n",
         "m:2: survey: heading= is required"},
        {"start\nsurvey x=0 y=0 length=10 width=10 spacing=0 heading=0 z=3\n",
         "m:2: survey: spacing=0 must be positive"},
        {"start\nsurvey x=0 y=0 length=10 width=-1 spacing=5 heading=0 z=3\n",
         "m:2: survey: width=-1 must not be negative"},
        {"start\nloiter\n", "m:2: loiter: seconds= is required"},
        {"start\nloiter seconds=10 radius=0\n", "m:2: loiter: radius=0 must be positive"},
        {"start\nsurface now\n", "m:2: surface: takes no keys"},
        {"start\nsurface\ngoto x=1 y=1 z=1\n", "m:3: goto: after surface"},
        {"start\nnavigation gps\n", "m:2: navigation: 'gps'"},
        {"start\nautopilot lqr\n", "m:2: autopilot: 'lqr'"},
        {"name\nstart\n", "m:1: name: give the mission a name"},
        {"start\nx=1\n", "m:2: 'x=1': a line starts with an item name"},
        {"start\ngoto =1 y=1 z=1\n", "m:2: '=1': a value without a key"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        gnc_mission m;
        gnc_error err;
        int rc = gnc_mission_parse(cases[i].text, strlen(cases[i].text), "m", &m, &err);
        if (rc == 0 || strncmp(err.msg, cases[i].want, strlen(cases[i].want)) != 0) {
            fprintf(stderr, "case %zu: got rc %d '%s', want '%s'\n", i, rc, rc ? err.msg : "",
                    cases[i].want);
            return 1;
        }
    }
    /* The example of interfaces.md parses, every item in it. */
    const char *ex = "# auvsim mission 1\n"
                     "name canyon head survey\n"
                     "start x=0 y=0 z=20 psi=45 u=1.5\n"
                     "current speed=0.3 toward=90\n"
                     "speed 1.5\n"
                     "radius 10\n"
                     "limits min_altitude=5 max_depth=300 max_time=3600\n"
                     "goto x=500 y=300 z=30\n"
                     "goto x=900 y=-200 altitude=15 speed=1.8 time=900\n"
                     "survey x=1000 y=0 length=400 width=200 spacing=50 heading=0 altitude=20\n"
                     "loiter seconds=60\n"
                     "surface\n";
    gnc_mission m;
    gnc_error err;
    ENSURE(gnc_mission_parse(ex, strlen(ex), "ex", &m, &err) == 0);
    ENSURE(strcmp(m.name, "canyon head survey") == 0);
    ENSURE(m.step_count == 2 + 10 + 2);
    ENSURE(m.steps[0].line == 8 && m.steps[1].line == 9 && m.steps[2].line == 10);
    ENSURE_NEAR(m.steps[1].time, 900, 0);
    ENSURE(m.steps[1].altitude_mode && m.steps[1].alt == 15);
    ENSURE(m.steps[0].max_depth == 300 && m.steps[0].min_altitude == 5);
    ENSURE_NEAR(m.current[1], 0.3, 1e-12);
    ENSURE(!m.current_known);
    double phi, th, psi;
    dyn_state_euler(&m.start, &phi, &th, &psi);
    ENSURE_NEAR(psi, 45 * DYN_DEG, 1e-12);
    /* a leg faster than the vehicle: refused with its line */
    const char *fast = "start\ngoto x=100 y=0 z=5 speed=2.5\n";
    gnc_mission m2;
    ENSURE(gnc_mission_parse(fast, strlen(fast), "f", &m2, &err) == 0);
    gnc_pilot p;
    dyn_env env;
    memset(&env, 0, sizeof env);
    ENSURE(gnc_pilot_init(&p, &m2, test_vehicle(), &env, 0.01, 10, -1, &err) != 0);
    ENSURE(strncmp(err.msg, "f:2: speed 2.5 m/s is beyond", 28) == 0);
    gnc_mission_free(&m2);
    /* an altitude leg where there is no floor */
    const char *alt = "start\ngoto x=100 y=0 altitude=5\n";
    ENSURE(gnc_mission_parse(alt, strlen(alt), "a", &m2, &err) == 0);
    ENSURE(gnc_pilot_init(&p, &m2, test_vehicle(), &env, 0.01, 10, -1, &err) != 0);
    ENSURE(strncmp(err.msg, "a:2: an altitude leg needs a world with a floor", 46) == 0);
    gnc_mission_free(&m2);
    gnc_mission_free(&m);
    return 0;
}

/* ------------------------------------------------------------------------
 * A fleet flying missions through the engine's control hook
 * ---------------------------------------------------------------------- */

#define FLEET_N 5

static uint64_t fly_fleet(eng_mode mode, int workers, gnc_mission *ms)
{
    static gnc_pilot pilots[FLEET_N];
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = test_vehicle();
    d.count = FLEET_N;
    d.mode = mode;
    d.workers = workers;
    d.control = gnc_fleet_control;
    d.control_ctx = pilots;
    eng_error err;
    gnc_error gerr;
    for (int i = 0; i < FLEET_N; i++)
        if (gnc_pilot_init(&pilots[i], &ms[i], test_vehicle(), &d.env, d.dt, 10, -1, &gerr) != 0)
            return 0;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f)
        return 0;
    for (int i = 0; i < FLEET_N; i++) {
        eng_fleet_states(f)[i] = ms[i].start;
        eng_fleet_commands(f)[i] = ms[i].start_cmd;
    }
    for (int n = 0; n < 3000; n++)
        eng_fleet_step(f);
    uint64_t h = eng_fleet_hash(f);
    for (int i = 0; i < FLEET_N; i++)
        h ^= (uint64_t)pilots[i].updates * 0x9e3779b97f4a7c15ULL * (uint64_t)(i + 1);
    eng_fleet_destroy(f);
    return h;
}

static int test_fleet_missions_deterministic(void)
{
    static gnc_mission ms[FLEET_N];
    for (int i = 0; i < FLEET_N; i++) {
        char text[300];
        snprintf(text, sizeof text,
                 "start x=%d y=0 z=%d psi=%d u=1.5\ncurrent speed=0.2 toward=%d\n"
                 "goto x=%d y=%d z=%d\ngoto x=0 y=0 z=10\n",
                 i * 10, 10 + i, 30 * i, 45 * i, 200 + 30 * i, -100 + 50 * i, 20 + 3 * i);
        gnc_error err;
        ENSURE(gnc_mission_parse(text, strlen(text), "fleet", &ms[i], &err) == 0);
    }
    const uint64_t ref = fly_fleet(ENG_MODE_SERIAL, 0, ms);
    ENSURE(ref != 0);
    ENSURE(fly_fleet(ENG_MODE_FLEET, 2, ms) == ref);
    ENSURE(fly_fleet(ENG_MODE_FLEET, 3, ms) == ref);
    ENSURE(fly_fleet(ENG_MODE_EQUATIONS, 2, ms) == ref);
    ENSURE(fly_fleet(ENG_MODE_EQUATIONS, 6, ms) == ref);
    for (int i = 0; i < FLEET_N; i++)
        gnc_mission_free(&ms[i]);
    return 0;
}

const test_case test_gnc_cases[] = {
    {"design_poles_and_surfaces", test_design_poles_and_surfaces},
    {"heading_step_smc", test_heading_step_smc},
    {"depth_step_smc", test_depth_step_smc},
    {"steps_pid", test_steps_pid},
    {"drift_compensation", test_drift_compensation},
    {"dead_reckoning", test_dead_reckoning},
    {"leg_capture", test_leg_capture},
    {"time_on_top", test_time_on_top},
    {"altitude_and_limits", test_altitude_and_limits},
    {"zero_order_hold", test_zero_order_hold},
    {"loiter_and_survey", test_loiter_and_survey},
    {"mission_errors", test_mission_errors},
    {"fleet_missions_deterministic", test_fleet_missions_deterministic},
    {NULL, NULL},
};
