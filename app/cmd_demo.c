/* SPDX-License-Identifier: MIT
 * auvsim demo: a built-in headless mission over the built-in bay, flown by
 * the vehicle's own autopilot (gnc/: sliding-mode control, line-of-sight
 * guidance, dead reckoning with the known current). The NPS AUV II leaves
 * the world origin on the shelf at 30 m above the floor, flies to the head
 * of the canyon, loiters there and surfaces, printing its telemetry. The
 * mission is an ordinary mission file (printed with --mission), so that
 * `auvsim mission run` flies exactly the same thing. */
#include "cli_util.h"
#include "wld.h"

#include "dyn.h"
#include "eng.h"
#include "gnc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The demo's mission, made from the bay's landmarks. */
static void demo_mission_text(char *buf, size_t size)
{
    ter_bay_desc bd = ter_bay_default();
    ter_bay_landmark lm[TER_BAY_LANDMARKS];
    ter_bay_landmarks(&bd, lm, TER_BAY_LANDMARKS);
    const double bearing = atan2(lm[1].y, lm[1].x) / DYN_DEG;
    snprintf(buf, size,
             "# auvsim mission 1\n"
             "# the built-in demo (auvsim demo --mission prints it)\n"
             "name shelf to the canyon head\n"
             "start x=0 y=0 z=20 psi=%.1f u=1.8\n"
             "current speed=0.0539 toward=21.8 known=1\n"
             "speed 1.8\n"
             "radius 15\n"
             "limits min_altitude=8 max_depth=400\n"
             "goto x=%.0f y=%.0f altitude=30\n"
             "loiter seconds=180 radius=40\n"
             "surface\n",
             bearing, lm[1].x, lm[1].y);
}

typedef struct demo_opts {
    double seconds, every;
    int print_mission;
} demo_opts;

static int demo_parse(int argc, char **argv, demo_opts *o)
{
    const char *seconds_s = NULL, *every_s = NULL, *mission = NULL;
    const cli_flag flags[] = {
        {"--seconds", "S", &seconds_s, "stop after S s (default: when the mission ends)"},
        {"--every", "S", &every_s, "telemetry interval, s (default 60)"},
        {"--mission", NULL, &mission, "print the demo's mission file and exit"},
    };
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, "auvsim demo [--seconds S] [--every S] [--mission]",
                       flags, (int)(sizeof flags / sizeof flags[0]), pos, 0, &npos);
    if (rc)
        return rc;
    o->seconds = 0;
    o->every = 60;
    o->print_mission = mission != NULL;
    if (seconds_s && cli_double("--seconds", seconds_s, &o->seconds))
        return CLI_USAGE;
    if (every_s && cli_double("--every", every_s, &o->every))
        return CLI_USAGE;
    if ((seconds_s && !(o->seconds > 0)) || !(o->every > 0)) {
        fprintf(stderr, "auvsim demo: --seconds and --every must be positive\n");
        return CLI_USAGE;
    }
    return 0;
}

/* v as printed with `decimals` decimals, a value that rounds to zero as 0
 * (printf shows a tiny negative fin angle as "-0.00"). */
static double shown(double v, int decimals)
{
    return fabs(v) < 0.5 * pow(10, -decimals) ? 0.0 : v;
}

static void telemetry(const dyn_state *s, double t, const gnc_report *r)
{
    const double u = sqrt(s->nu[0] * s->nu[0] + s->nu[1] * s->nu[1] + s->nu[2] * s->nu[2]);
    char alt[16] = "-";
    if (r->has_altitude)
        snprintf(alt, sizeof alt, "%.1f", r->altitude);
    printf("%7.1f %8.1f %8.1f %7.2f %7s %7.1f %6.2f %6.0f %7.2f %7.2f %6.1f %4d\n", t, s->pos[0],
           s->pos[1], s->pos[2], alt, dyn_heading(s) / DYN_DEG, u / 0.514444, s->act[DYN_ACT_RPM],
           shown(s->act[DYN_ACT_RUDDER] / DYN_DEG, 2), shown(s->act[DYN_ACT_STERN] / DYN_DEG, 2),
           shown(r->xte, 1), r->leg);
}

int cmd_demo(int argc, char **argv)
{
    demo_opts o;
    int rc = demo_parse(argc, argv, &o);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    char text[2048];
    demo_mission_text(text, sizeof text);
    if (o.print_mission) {
        fputs(text, stdout);
        return CLI_OK;
    }
    static dyn_vehicle v;
    static wld_world w;
    static gnc_mission m;
    static gnc_pilot pilot;
    dyn_error derr;
    gnc_error gerr;
    if (dyn_vehicle_load_or_default(NULL, &v, &derr) != 0) {
        fprintf(stderr, "%s\n", derr.msg);
        return CLI_BAD_INPUT;
    }
    char wmsg[600];
    if (wld_open(&w, "bay", &v, NULL, wmsg, sizeof wmsg) != 0) {
        fprintf(stderr, "auvsim demo: %s\n", wmsg);
        return CLI_BAD_INPUT;
    }
    const double dt = 0.01;
    if (gnc_mission_parse(text, strlen(text), "demo", &m, &gerr) != 0 ||
        (memcpy(w.env.current, m.current, sizeof m.current),
         gnc_pilot_init(&pilot, &m, &v, &w.env, dt, 10, -1, &gerr) != 0)) {
        fprintf(stderr, "auvsim demo: %s\n", gerr.msg);
        wld_close(&w);
        return CLI_BAD_INPUT;
    }
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = &v;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.dt = dt;
    d.env = w.env;
    d.control = gnc_fleet_control;
    d.control_ctx = &pilot;
    eng_error eerr;
    eng_fleet *fleet = eng_fleet_create(&d, &eerr);
    if (!fleet) {
        fprintf(stderr, "auvsim demo: %s\n", eerr.msg);
        gnc_mission_free(&m);
        wld_close(&w);
        return CLI_BAD_INPUT;
    }
    dyn_state *s = eng_fleet_states(fleet);
    s[0] = m.start;
    pilot.floor_known = &eng_fleet_forces(fleet)[0].floor; /* the altimeter's floor */
    eng_fleet_commands(fleet)[0] = m.start_cmd;
    printf("auvsim demo: %s over the built-in bay (%d x %d posts, %.0f m spacing), current "
           "0.05 m/s N, 0.02 m/s E (known to the navigator)\n",
           v.name, w.grid.cols, w.grid.rows, w.grid.dx);
    printf("mission \"%s\" (auvsim demo --mission prints it): to the canyon head at 30 m above "
           "the floor, at most 400 m deep, 1.8 m/s; loiter, surface.\nautopilot %s, navigation "
           "%s; telemetry every %.0f s\n\n",
           m.name, gnc_law_name(pilot.ap.law), gnc_nav_mode_name(m.nav), o.every);
    printf("%7s %8s %8s %7s %7s %7s %6s %6s %7s %7s %6s %4s\n", "t s", "north m", "east m",
           "depth", "alt m", "hdg deg", "kn", "rpm", "rud deg", "stn deg", "xte m", "leg");
    const long n_every = lround(o.every / dt);
    const long n_max = lround((o.seconds > 0 ? o.seconds : 3 * m.planned_s + 600) / dt);
    gnc_report r;
    gnc_pilot_report(&pilot, &s[0], &r);
    telemetry(&s[0], 0, &r);
    long n = 0;
    int failed = 0;
    while (n < n_max && pilot.phase != GNC_PHASE_DONE) {
        if (eng_fleet_step(fleet)) {
            fprintf(stderr, "auvsim demo: t = %.2f s: %s\n", (double)n * dt,
                    eng_fleet_frozen_reason(fleet, 0));
            failed = 1;
            break;
        }
        n++;
        gnc_event e;
        while (gnc_pilot_next_event(&pilot, &e))
            printf("        [%.1f s] %s (line %d): %s\n", e.t, e.kind, e.leg, e.detail);
        gnc_pilot_report(&pilot, &s[0], &r);
        if (n % n_every == 0 || pilot.phase == GNC_PHASE_DONE)
            telemetry(&s[0], (double)n * dt, &r);
    }
    const double t = (double)n * dt;
    if (!failed) {
        if (pilot.phase == GNC_PHASE_DONE)
            printf("\nmission %s at %.0f s; final position %.1f m N, %.1f m E, depth %.1f m; "
                   "navigation error %.2f m\n",
                   pilot.aborted ? "aborted" : "complete", t, s[0].pos[0], s[0].pos[1],
                   s[0].pos[2], hypot(r.nav[0] - s[0].pos[0], r.nav[1] - s[0].pos[1]));
        else
            printf("\nmission stopped after %.0f s (--seconds) at line %d; position %.1f m N, "
                   "%.1f m E, depth %.1f m\n",
                   t, r.leg, s[0].pos[0], s[0].pos[1], s[0].pos[2]);
    }
    eng_fleet_destroy(fleet);
    const int aborted = pilot.aborted;
    gnc_mission_free(&m);
    wld_close(&w);
    return failed ? CLI_BAD_INPUT : aborted ? 4 : CLI_OK;
}
