/* SPDX-License-Identifier: MIT
 * auvsim demo: a built-in headless mission over the built-in bay. The NPS
 * AUV II leaves the world origin on the shelf, flies to the head of the
 * canyon and follows its axis seaward under a simple heading and depth
 * autopilot, holding a set altitude over the sea floor, and prints its
 * telemetry. Everything it needs is compiled in (vehicle and terrain). */
#include "cli_util.h"

#include "dyn.h"
#include "ter.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct waypoint {
    double x, y, depth; /* world metres (north, east, down) */
} waypoint;

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* Heading: +rudder turns to port, so the rudder opposes the heading error
 * (proportional on the error, derivative on the yaw rate). Depth: a pitch
 * demand from the depth error, and the stern planes (+ pitches the nose
 * down) drive pitch towards it. Gains set by hand for 1.5 m/s. */
static void autopilot(const dyn_vehicle *v, const dyn_state *s, double psi_des, double z_des,
                      double rpm, dyn_command *c)
{
    double phi, th, psi;
    dyn_state_euler(s, &phi, &th, &psi);
    double e_psi = dyn_angle_unwrap(0, psi_des - psi);
    double rud = -(1.5 * e_psi - 6.0 * s->nu[5]);
    double th_des = -clampd(0.08 * (z_des - s->pos[2]), -0.35, 0.35);
    double stern = 2.0 * (th - th_des) + 4.0 * s->nu[4];
    double lim_r = v->act_max[DYN_ACT_RUDDER], lim_s = v->act_max[DYN_ACT_STERN];
    c->act[DYN_ACT_RUDDER] = clampd(rud, -lim_r, lim_r);
    c->act[DYN_ACT_STERN] = clampd(stern, -lim_s, lim_s);
    c->act[DYN_ACT_BOW_PORT] = c->act[DYN_ACT_BOW_STBD] = 0;
    c->act[DYN_ACT_RPM] = rpm;
}

int cmd_demo(int argc, char **argv)
{
    const char *seconds_s = NULL, *every_s = NULL;
    const cli_flag flags[] = {
        {"--seconds", "S", &seconds_s, "mission length, s (default 2400)"},
        {"--every", "S", &every_s, "telemetry interval, s (default 60)"},
    };
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, "auvsim demo [--seconds S] [--every S]", flags,
                       (int)(sizeof flags / sizeof flags[0]), pos, 0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    double seconds = 2400, every = 60;
    if (seconds_s && cli_double("--seconds", seconds_s, &seconds))
        return CLI_USAGE;
    if (every_s && cli_double("--every", every_s, &every))
        return CLI_USAGE;
    if (!(seconds > 0) || !(every > 0)) {
        fprintf(stderr, "auvsim demo: --seconds and --every must be positive\n");
        return CLI_USAGE;
    }

    static dyn_vehicle v;
    dyn_error derr;
    if (dyn_vehicle_load_or_default(NULL, &v, &derr) != 0) {
        fprintf(stderr, "%s\n", derr.msg);
        return CLI_BAD_INPUT;
    }
    ter_grid bay;
    ter_error terr;
    if (ter_world(&bay, "bay", &terr) != TER_OK) {
        fprintf(stderr, "auvsim demo: %s\n", terr.msg);
        return CLI_BAD_INPUT;
    }
    /* Waypoints: the origin, then the canyon's landmarks seaward; the
     * depth wanted is `alt` above the floor, never deeper than max_depth. */
    const double alt = 30, max_depth = 400, speed = 1.8, rpm = 795.7747 * speed, dt = 0.01;
    ter_bay_desc bd = ter_bay_default();
    ter_bay_landmark lm[TER_BAY_LANDMARKS];
    ter_bay_landmarks(&bd, lm, TER_BAY_LANDMARKS);
    waypoint wps[4];
    const int nwp = 4;
    for (int i = 0; i < nwp; i++) {
        wps[i].x = lm[i].x; /* origin, canyon_head, canyon_shelf, canyon_shelf_break */
        wps[i].y = lm[i].y;
        wps[i].depth = max_depth;
    }
    dyn_state s = dyn_state_zero();
    s.pos[2] = 20;
    s.nu[0] = speed;
    s.act[DYN_ACT_RPM] = rpm;
    dyn_command cmd = {{0, 0, 0, 0, rpm}};
    dyn_env env = {.current = {0.05, 0.02, 0}}; /* a gentle current to the north-north-east */
    int wp = 1;
    printf("auvsim demo: %s over the built-in bay (%d x %d posts, %.0f m spacing), "
           "current 0.05 m/s N, 0.02 m/s E\n",
           v.name, bay.cols, bay.rows, bay.dx);
    printf("mission: from the origin to the canyon head (%.0f m N, %.0f m E), then down the "
           "canyon axis;\n%.1f m/s, %.0f m above the floor (at most %.0f m deep); telemetry "
           "every %.0f s\n\n",
           lm[1].x, lm[1].y, speed, alt, max_depth, every);
    printf("%7s %8s %8s %7s %7s %7s %7s %6s %6s %7s %7s %3s\n", "t s", "north m", "east m",
           "depth", "floor", "alt m", "hdg deg", "kn", "rpm", "rud deg", "stn deg", "wp");
    long n_total = lround(seconds / dt), n_every = lround(every / dt);
    for (long n = 0; n <= n_total; n++) {
        double floor = ter_depth(&bay, s.pos[0], s.pos[1]);
        if (n % n_every == 0 || n == n_total) {
            double u = sqrt(s.nu[0] * s.nu[0] + s.nu[1] * s.nu[1] + s.nu[2] * s.nu[2]);
            printf("%7.1f %8.1f %8.1f %7.2f %7.1f %7.1f %7.1f %6.2f %6.0f %7.2f %7.2f %3d\n",
                   (double)n * dt, s.pos[0], s.pos[1], s.pos[2], floor, floor - s.pos[2],
                   dyn_heading(&s) / DYN_DEG, u / 0.514444, s.act[DYN_ACT_RPM],
                   s.act[DYN_ACT_RUDDER] / DYN_DEG, s.act[DYN_ACT_STERN] / DYN_DEG, wp);
        }
        if (n == n_total)
            break;
        const waypoint *w = &wps[wp];
        double dxw = w->x - s.pos[0], dyw = w->y - s.pos[1];
        if (hypot(dxw, dyw) < 30 && wp < nwp - 1)
            wp++;
        double z_des = w->depth;
        if (isfinite(floor) && z_des > floor - alt)
            z_des = floor - alt; /* terrain following: hold the altitude */
        if (z_des < 5)
            z_des = 5;
        autopilot(&v, &s, atan2(dyw, dxw), z_des, rpm, &cmd);
        if (dyn_step(&v, &s, &cmd, &env, dt, DYN_RK4, NULL, NULL, NULL, &derr) != DYN_OK) {
            fprintf(stderr, "auvsim demo: t = %.2f s: %s\n", (double)n * dt, derr.msg);
            ter_grid_free(&bay);
            return CLI_BAD_INPUT;
        }
    }
    printf("\nmission complete: %.0f s simulated; final position %.1f m N, %.1f m E, depth "
           "%.1f m\n",
           seconds, s.pos[0], s.pos[1], s.pos[2]);
    ter_grid_free(&bay);
    return CLI_OK;
}
