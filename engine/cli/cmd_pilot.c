/* SPDX-License-Identifier: MIT
 * auvsim pilot: the desktop piloting window (issue 6). The window is not
 * built yet; what is here is the contract's display check, so that the
 * README's main-job command falls back to the demo. */
#include "cli_util.h"

#include <stdlib.h>

int cmd_pilot(int argc, char **argv)
{
    const char *vehicle = NULL, *world = NULL, *tape = NULL, *record = NULL, *frames = NULL,
               *shot = NULL;
    const cli_flag flags[] = {
        {"--vehicle", "F", &vehicle, "vehicle file (default vehicles/nps_auv2.h)"},
        {"--world", "W", &world, "open | sea | pool | bay | terrain:FILE (default bay)"},
        {"--tape", "F", &tape, "replay this tape"},
        {"--record", "F", &record, "record the run to this tape"},
        {"--frames", "N", &frames, "render N frames, then exit (tests)"},
        {"--screenshot", "F.png", &shot, "with --frames: write the last frame as PNG"},
    };
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, "auvsim pilot [--vehicle F] [--world W] [--tape F] "
                       "[--record F] [--frames N --screenshot F.png]",
                       flags, (int)(sizeof flags / sizeof flags[0]), pos, 0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc != 0)
        return rc;
    const char *x = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
    if ((!x || !*x) && (!wl || !*wl) && !frames) {
        fprintf(stderr, "auvsim pilot: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                        "run 'auvsim demo' for the headless mission\n");
        return CLI_NO_DISPLAY;
    }
    fprintf(stderr, "auvsim pilot: not built yet (the piloting window is issue 6)\n");
    return CLI_USAGE;
}

/* auvsim stress: the constraint stress test (issue 8). */
int cmd_stress(int argc, char **argv)
{
    const char *vehicles = NULL, *seconds = NULL, *seed = NULL, *world = NULL;
    const cli_flag flags[] = {
        {"--vehicles", "N", &vehicles, "vehicles in the fleet"},
        {"--seconds", "S", &seconds, "simulated seconds per vehicle"},
        {"--seed", "K", &seed, "seed of the random command programs"},
        {"--world", "W", &world, "pool | bay | sea | terrain:FILE"},
    };
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1,
                       "auvsim stress --vehicles N --seconds S --seed K [--world W]   "
                       "(not built yet: issue 8)",
                       flags, (int)(sizeof flags / sizeof flags[0]), pos, 0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    fprintf(stderr, "auvsim stress: not built yet (dynamic constraints are issue 8)\n");
    return CLI_USAGE;
}
