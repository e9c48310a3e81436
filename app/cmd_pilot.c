/* SPDX-License-Identifier: MIT
 * auvsim pilot: the desktop piloting window (issue 6). The work is in ui/
 * (window, panels, input) and render/ (drawing); this is the command line. */
#include "cli_dis.h"
#include "cli_util.h"
#include "gnc.h"
#include "ui.h"
#include "wld.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_panels(const char *panels, unsigned *out)
{
    if (strcmp(panels, "all") == 0) {
        *out = (1u << UI_PANEL_COUNT) - 1;
        return 0;
    }
    if (strcmp(panels, "none") == 0) {
        *out = 1u << 31; /* no panel bit, but not "the default layout" */
        return 0;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", panels);
    *out = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        ui_panel_id p = ui_panel_find(t);
        if (p == UI_PANEL_COUNT) {
            fprintf(stderr, "auvsim pilot: --panels: unknown panel '%s' (master, controls, "
                            "performance, frames, recorder, velocities, contour, terrain, "
                            "coefficients, forces, dis, engine, mission, sensors, all, none)\n", t);
            return -1;
        }
        *out |= 1u << p;
    }
    return 0;
}

/* --rate HZ: the mission's update rate, bounded as `mission run`'s --rate
 * is (1 to 1000 Hz, at most one update per step of the window's sim). */
static int parse_rate(const char *text, int have_mission, double *out)
{
    double hz;
    if (cli_double("--rate", text, &hz) != 0)
        return -1;
    if (!have_mission) {
        fprintf(stderr, "auvsim pilot: --rate %s: needs --mission (the autopilot's update "
                        "rate)\n", text);
        return -1;
    }
    const double dt = eng_sim_default_def().fleet.dt;
    if (!(hz >= 1 && hz <= 1000) || hz * dt > 1.0 + 1e-9) {
        fprintf(stderr, "auvsim pilot: --rate %g Hz: use 1 to %g Hz (at most one update per "
                        "%g s step)\n", hz, fmin(1000, 1 / dt), dt);
        return -1;
    }
    *out = hz;
    return 0;
}

int cmd_pilot(int argc, char **argv)
{
    const char *vehicle = NULL, *world = NULL, *tape = NULL, *record = NULL, *frames = NULL,
               *shot = NULL, *view = NULL, *size = NULL, *panels = NULL, *novsync = NULL,
               *full = NULL, *bay_posts = NULL, *help = NULL, *grid = NULL, *pin = NULL,
               *verbose = NULL, *effects = NULL, *start = NULL, *heading = NULL, *mode = NULL,
               *workers = NULL, *no_auto = NULL, *ui_scale = NULL, *loop = NULL,
               *no_rt = NULL, *mission = NULL, *time_scale = NULL, *rate = NULL;
    cli_dis_opts dis;
    const cli_flag base[] = {
        {"--vehicle", "F", &vehicle, "vehicle file (default vehicles/nps_auv2.h)"},
        {"--world", "W", &world, "bay | pool | open | sea | terrain:FILE (default bay)"},
        {"--tape", "F", &tape, "replay this tape"},
        {"--mission", "F", &mission,
         "the autopilot flies this mission (C takes over, A hands back)"},
        {"--rate", "HZ", &rate,
         "with --mission: the autopilot and navigator update rate, as mission run's (default 10)"},
        {"--time-scale", "X", &time_scale, "sim seconds per wall second, 0.01..1000 (default 1)"},
        {"--record", "F", &record, "record the run to this tape"},
        {"--frames", "N", &frames, "render N frames, print the median frame time, exit"},
        {"--screenshot", "F.png", &shot, "with --frames: write the last frame as PNG"},
        {"--view", "V", &view, "orbit | detached | cockpit | satellite (default orbit)"},
        {"--size", "WxH", &size, "window size in pixels (default 1280x720)"},
        {"--panels", "LIST", &panels, "panels shown: all, none, or names joined by commas"},
        {"--show-help", NULL, &help, "start with the help overlay shown"},
        {"--grid", NULL, &grid, "start with the terrain's wireframe grid on"},
        {"--no-vsync", NULL, &novsync, "do not wait for the display's refresh"},
        {"--fullscreen", NULL, &full, "start full screen"},
        {"--bay-posts", "N", &bay_posts, "posts per side of the built-in bay (default 4097)"},
        {"--mode", "M", &mode, "serial | equations | fleet: how the dynamics step (default equations)"},
        {"--workers", "N", &workers, "threads besides the dynamics thread (default 6: the six equation workers)"},
        {"--no-auto-res", NULL, &no_auto, "fixed terrain levels (auto-resolution off)"},
        {"--ui-scale", "X", &ui_scale, "panels and text scale, 0.5..4 (default: from the display)"},
        {"--loop", NULL, &loop, "with --tape: play it again at its end"},
        {"--no-realtime", NULL, &no_rt, "the dynamics at normal priority (default: SCHED_FIFO when allowed)"},
        {"--pin", NULL, &pin, "place the dynamics, workers, terrain and render threads on cores (hwloc)"},
        {"--verbose", NULL, &verbose, "print where the threads run, and the engine's figures on exit"},
        {"--start", "NAME|X,Y", &start,
         "start over a bay landmark (canyon_head, canyon_shelf_break, ...) or at X,Y m, "
         "20 m above the floor"},
        {"--heading", "DEG", &heading, "with --start: the heading, deg from north"},
        {"--effects", "LIST", &effects,
         "scene effects: all (default), none, or names joined by commas, '-name' takes one "
         "away (sun, slope, contours, detail, snow, absorption, caustics, surface, lod)"},
    };
    enum { NBASE = sizeof base / sizeof base[0] };
    cli_flag flags[NBASE + CLI_DIS_NFLAGS];
    memcpy(flags, base, sizeof base);
    cli_dis_flags(&dis, flags + NBASE);
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1,
                       "auvsim pilot [--vehicle F] [--world W] [--tape F] [--record F] "
                       "[--frames N --screenshot F.png] [--view V] [--size WxH] "
                       "[--dis HOST:PORT ...]",
                       flags, NBASE + CLI_DIS_NFLAGS, pos, 0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc != 0)
        return rc;
    ui_def d = ui_default_def();
    /* The world and vehicle are loaded by the window: it fills the origin,
     * marking and mass that cli_dis_def leaves. */
    int dis_on = 0;
    rc = cli_dis_def("auvsim pilot", &dis, NULL, NULL, 1, NULL, &d.dis, &dis_on);
    if (rc)
        return rc;
    d.dis_on = dis_on != 0;
    d.dis_origin_given = dis.origin != NULL;
    d.vehicle_path = vehicle;
    d.world = world ? world : "bay";
    d.tape_path = tape;
    d.record_path = record;
    d.vsync = !novsync && !frames;
    d.fullscreen = full != NULL;
    d.help = help != NULL;
    d.grid = grid != NULL;
    d.pin = pin != NULL;
    d.verbose = verbose != NULL;
    long nframes = 0;
    if (frames && cli_int("--frames", frames, &nframes) != 0)
        return CLI_USAGE;
    if (frames && nframes < 1) {
        fprintf(stderr, "auvsim pilot: --frames %ld: draw at least 1 frame (leave --frames out "
                        "to fly interactively)\n", nframes);
        return CLI_USAGE;
    }
    if (mode) {
        d.mode = eng_mode_find(mode);
        if (d.mode == ENG_MODE_COUNT || d.mode == ENG_MODE_AUTO) {
            fprintf(stderr, "auvsim pilot: --mode: unknown mode '%s' (serial, equations, fleet)\n",
                    mode);
            return CLI_USAGE;
        }
    }
    if (workers) {
        long nw;
        if (cli_int("--workers", workers, &nw) != 0)
            return CLI_USAGE;
        if (nw > 255) {
            fprintf(stderr, "auvsim pilot: --workers %ld: at most 255\n", nw);
            return CLI_USAGE;
        }
        d.workers = (int)nw;
        /* As for run: --workers 0 alone is serial. */
        if (nw == 0 && !mode)
            d.mode = ENG_MODE_SERIAL;
        if (nw == 0 && d.mode != ENG_MODE_SERIAL) {
            fprintf(stderr, "auvsim pilot: --mode %s needs --workers 1 or more\n",
                    eng_mode_name(d.mode));
            return CLI_USAGE;
        }
    }
    d.auto_res = !no_auto;
    if (time_scale) {
        double ts;
        if (cli_double("--time-scale", time_scale, &ts) != 0)
            return CLI_USAGE;
        if (!(ts >= 0.01 && ts <= 1000)) {
            fprintf(stderr, "auvsim pilot: --time-scale %g: must be 0.01 to 1000\n", ts);
            return CLI_USAGE;
        }
        d.time_scale = ts;
    }
    if (mission && start) {
        fprintf(stderr, "auvsim pilot: --start with --mission: the mission's start item says "
                        "where the vehicle starts\n");
        return CLI_USAGE;
    }
    if (rate && parse_rate(rate, mission != NULL, &d.mission_rate_hz) != 0)
        return CLI_USAGE;
    if (mission && tape) {
        fprintf(stderr, "auvsim pilot: --mission and --tape: the tape's commands would fight "
                        "the autopilot (a mission's tape replays with --tape alone)\n");
        return CLI_USAGE;
    }
    d.loop = loop != NULL;
    if (no_rt)
        d.rt_priority = 0;
    if (ui_scale) {
        double sc;
        if (cli_double("--ui-scale", ui_scale, &sc) != 0)
            return CLI_USAGE;
        if (!(sc >= 0.5 && sc <= 4)) {
            fprintf(stderr, "auvsim pilot: --ui-scale %g: must be 0.5 to 4\n", sc);
            return CLI_USAGE;
        }
        d.ui_scale = sc;
    }
    {
        /* A mistyped world is a usage error naming the worlds; only
         * terrain:FILE or a path goes to the file system. */
        char wmsg[512];
        if (wld_check_name(d.world, wmsg, sizeof wmsg) != 0) {
            fprintf(stderr, "auvsim pilot: --world: %s\n", wmsg);
            return CLI_USAGE;
        }
    }
    if (bay_posts) {
        long bp;
        if (cli_int("--bay-posts", bay_posts, &bp) != 0)
            return CLI_USAGE;
        d.bay_posts = (int)bp;
    }
    if (view) {
        d.view = ren_view_find(view);
        if (d.view == REN_VIEW_COUNT) {
            fprintf(stderr,
                    "auvsim pilot: unknown view '%s' (orbit, detached, cockpit, satellite)\n", view);
            return CLI_USAGE;
        }
    }
    if (size) {
        int w, h;
        char tail;
        if (sscanf(size, "%dx%d%c", &w, &h, &tail) != 2 || w < 64 || h < 64 || w > 8192 ||
            h > 8192) {
            fprintf(stderr, "auvsim pilot: --size: '%s' is not WxH (64..8192)\n", size);
            return CLI_USAGE;
        }
        d.width = w;
        d.height = h;
    }
    if (panels && parse_panels(panels, &d.panels) != 0)
        return CLI_USAGE;
    d.start = start;
    if (heading) {
        char *end = NULL;
        double hd = strtod(heading, &end);
        if (!start || end == heading || *end || !isfinite(hd)) {
            fprintf(stderr, "auvsim pilot: --heading: '%s' %s\n", heading,
                    start ? "is not a number of degrees" : "needs --start");
            return CLI_USAGE;
        }
        d.start_heading = hd * DYN_DEG;
    }
    if (effects) {
        char ferr[256];
        if (ren_fx_parse(effects, &d.effects, ferr, sizeof ferr) != 0) {
            fprintf(stderr, "auvsim pilot: --effects: %s\n", ferr);
            return CLI_USAGE;
        }
    }
    /* Usage errors first, then whether there is a display. */
    const char *x = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
    const bool have_display = (x && *x) || (wl && *wl);
    if (!have_display && !frames) {
        fprintf(stderr, "auvsim pilot: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                        "run 'auvsim demo' for the headless mission\n");
        return CLI_NO_DISPLAY;
    }
    /* Without a display, --frames draws headless (EGL surfaceless, no X
     * server needed); with one, in a window. */
    d.window = have_display;
    d.threaded = true;
    /* The mission outlives the window (the pilot reads it). */
    static gnc_mission ms;
    if (mission) {
        gnc_error ge;
        if (gnc_mission_load(mission, &ms, &ge) != 0) {
            fprintf(stderr, "%s\n", ge.msg);
            return CLI_BAD_INPUT;
        }
        d.mission = &ms;
    }
    char err[1024];
    ui_app *app = ui_create(&d, err, sizeof err);
    if (!app) {
        fprintf(stderr, "auvsim pilot: %s\n", err);
        if (mission)
            gnc_mission_free(&ms);
        return CLI_BAD_INPUT;
    }
    double median = NAN;
    int r = ui_run(app, (int)nframes, shot, frames ? &median : NULL);
    if (frames) {
        char fxs[160];
        ren_fx_format(d.effects, fxs, sizeof fxs);
        printf("frames %ld at %dx%d, median frame time %.2f ms (%.1f fps); %s; effects %s\n",
               nframes, d.width, d.height, median, median > 0 ? 1000.0 / median : 0.0,
               ui_renderer_info(app), fxs);
        if (shot && r == 0)
            printf("screenshot %s\n", shot);
    }
    if (d.dis_on && ui_dis_link(app)) {
        net_link_stop(ui_dis_link(app));
        net_stats ns = net_link_stats(ui_dis_link(app));
        char buf[600];
        net_stats_format(&ns, buf, sizeof buf);
        printf("dis: %d other entities in the last frame; %s\n", ui_dis_remote_count(app), buf);
    }
    bool aborted = false;
    if (mission) {
        char sum[600];
        ui_mission_summary(app, sum, sizeof sum, &aborted);
        printf("%s\n", sum);
    }
    ui_destroy(app);
    if (mission)
        gnc_mission_free(&ms);
    /* As `mission run`: 4 when the mission was aborted. */
    return r != 0 ? CLI_BAD_INPUT : aborted ? 4 : CLI_OK;
}
