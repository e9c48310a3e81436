/* SPDX-License-Identifier: MIT
 * auvsim bench dynamics|engine|terrain|frames [--quick] [--csv F] */
#include "cli_util.h"

#include "bench.h"

#include <string.h>

int cmd_bench(int argc, char **argv)
{
    const char *quick = NULL, *csv = NULL, *vehicle = NULL;
    const cli_flag flags[] = {
        {"--quick", NULL, &quick, "a small subset (seconds), for tests"},
        {"--csv", "F", &csv, "also write the table as CSV"},
        {"--vehicle", "F", &vehicle, "vehicle file (dynamics, engine)"},
    };
    const char *usage = "auvsim bench dynamics|engine|terrain|frames [--quick] [--csv F]";
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, usage, flags, (int)(sizeof flags / sizeof flags[0]), pos,
                       1, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (npos != 1) {
        fprintf(stderr, "auvsim bench: which benchmark? (dynamics, engine, terrain, frames)\n");
        cli_print_usage(stderr, usage, flags, (int)(sizeof flags / sizeof flags[0]));
        return CLI_USAGE;
    }
    char command[512];
    snprintf(command, sizeof command, "auvsim bench %s%s%s%s", pos[0], quick ? " --quick" : "",
             csv ? " --csv " : "", csv ? csv : "");
    bench_opts o = {.quick = quick != NULL, .csv_path = csv, .vehicle = vehicle,
                    .command = command};
    if (strcmp(pos[0], "dynamics") == 0)
        return bench_dynamics(&o);
    if (strcmp(pos[0], "terrain") == 0)
        return bench_terrain(&o);
    if (strcmp(pos[0], "engine") == 0)
        return bench_engine(&o);
    if (strcmp(pos[0], "frames") == 0) {
        fprintf(stderr, "auvsim bench frames: not built yet (the frame-rate benchmark is issue 7)\n");
        return CLI_USAGE;
    }
    fprintf(stderr, "auvsim bench: unknown benchmark '%s' (dynamics, engine, terrain, frames)\n",
            pos[0]);
    return CLI_USAGE;
}
