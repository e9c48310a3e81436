/* SPDX-License-Identifier: MIT
 * auvsim: the program. Dispatches to the subcommands of
 * shared/docs/interfaces.md; the work lives in the libraries. */
#include "cli_util.h"

#include <stdio.h>
#include <string.h>

static const struct {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"pilot", cmd_pilot, "the desktop piloting window (the main job)"},
    {"run", cmd_run, "run a vehicle through a tape headless, as fast as possible, to CSV"},
    {"mission", cmd_mission, "mission run F | mission check F: fly a mission file under the autopilot"},
    {"demo", cmd_demo, "a built-in headless mission over the built-in bay, printing telemetry"},
    {"bench", cmd_bench, "benchmark tables: dynamics | engine | terrain | frames | worlds"},
    {"stress", cmd_stress, "constraint and collision stress test"},
    {"terrain", cmd_terrain, "terrain info F | terrain mesh ...: inspect grids and VTRA meshes"},
    {"dis", cmd_dis, "dis play F.pcap --dis HOST:PORT | dis dump F.pcap: DIS logs"},
    {"vehicle", cmd_vehicle, "vehicle check F | vehicle save F OUT: validate and re-save files"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: auvsim SUBCOMMAND [options]   (auvsim SUBCOMMAND --help for its options)\n\n"
               "auvsim %s: a real-time 6-DOF dynamic simulator for autonomous underwater vehicles\n"
               "(after Lewicz, NPS 1990). Subcommands:\n",
            AUVSIM_VERSION);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-9s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nexit codes: 0 success, 1 bad input file or a failed run, 2 usage error,\n"
               "3 no display (pilot), 4 mission aborted (mission run)\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("auvsim %s\n", AUVSIM_VERSION);
        return CLI_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "auvsim: unknown subcommand '%s'\n\n", argv[1]);
    usage(stderr);
    return CLI_USAGE;
}
