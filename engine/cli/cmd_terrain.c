/* SPDX-License-Identifier: MIT
 * auvsim terrain: being written (issue 5). */
#include "cli_util.h"

int cmd_terrain(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "auvsim terrain: not built yet (issue 5)\n");
    return CLI_USAGE;
}
