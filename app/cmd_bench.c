/* SPDX-License-Identifier: MIT
 * auvsim bench dynamics|engine|terrain|paging|frames|worlds|gnc|nav|sonar [--quick] [--csv F] [--plot F.png] [--size WxH] */
#include "cli_util.h"

#include "bench.h"

#include <string.h>

int cmd_bench(int argc, char **argv)
{
    const char *quick = NULL, *csv = NULL, *vehicle = NULL, *plot = NULL, *size = NULL;
    const cli_flag flags[] = {
        {"--quick", NULL, &quick, "a small subset (seconds), for tests"},
        {"--csv", "F", &csv, "also write the table as CSV"},
        {"--vehicle", "F", &vehicle, "vehicle file (dynamics, engine)"},
        {"--plot", "F.png", &plot, "frames: the plot (default beside the CSV, or frames.png)"},
        {"--size", "WxH", &size, "frames: target size in pixels (default 1280x720)"},
    };
    const char *usage = "auvsim bench dynamics|engine|terrain|paging|frames|worlds|gnc|nav|sonar [--quick] [--csv F] "
                        "[--plot F.png] [--size WxH]";
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, usage, flags, (int)(sizeof flags / sizeof flags[0]), pos,
                       1, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (npos != 1) {
        fprintf(stderr,
                "auvsim bench: which benchmark? (dynamics, engine, terrain, frames, worlds, gnc, nav, sonar)\n");
        cli_print_usage(stderr, usage, flags, (int)(sizeof flags / sizeof flags[0]));
        return CLI_USAGE;
    }
    int width = 0, height = 0;
    if (size) {
        char tail = 0;
        if (sscanf(size, "%dx%d%c", &width, &height, &tail) != 2 || width < 16 || height < 16 ||
            width > 16384 || height > 16384) {
            fprintf(stderr, "auvsim bench: --size wants WxH in pixels (16..16384), got '%s'\n",
                    size);
            return CLI_USAGE;
        }
    }
    char command[1024];
    snprintf(command, sizeof command, "auvsim bench %s%s%s%s%s%s%s%s", pos[0],
             quick ? " --quick" : "", csv ? " --csv " : "", csv ? csv : "",
             plot ? " --plot " : "", plot ? plot : "", size ? " --size " : "", size ? size : "");
    bench_opts o = {.quick = quick != NULL, .csv_path = csv, .vehicle = vehicle,
                    .command = command, .plot_path = plot, .width = width, .height = height};
    static const struct {
        const char *name;
        int (*fn)(const bench_opts *);
    } benches[] = {{"dynamics", bench_dynamics},
                   {"terrain", bench_terrain},
                   {"paging", bench_paging},
                   {"engine", bench_engine},
                   {"frames", bench_frames},
                   {"worlds", bench_worlds},
                   {"gnc", bench_gnc},
                   {"nav", bench_nav},
                   {"sonar", bench_sonar}};
    for (size_t i = 0; i < sizeof benches / sizeof benches[0]; i++) {
        if (strcmp(pos[0], benches[i].name) == 0) {
            bench_probe run;
            bench_probe_start(&run);
            const int status = benches[i].fn(&o);
            /* The load the table was taken under, at its end too (the
             * header has it at the start), and how much of a core other
             * processes took while it ran. */
            bench_print_footer(&run);
            return status;
        }
    }
    fprintf(stderr, "auvsim bench: unknown benchmark '%s' (dynamics, engine, terrain, frames, worlds, gnc, nav, sonar)\n",
            pos[0]);
    return CLI_USAGE;
}
