/* SPDX-License-Identifier: MIT
 * The --dis options shared by run, pilot and (once it lands) mission:
 * flags, checks, and the net_def they make (docs/dis.md). */
#ifndef AUVSIM_CLI_DIS_H
#define AUVSIM_CLI_DIS_H

#include "cli_util.h"
#include "net.h"
#include "wld.h"

#define CLI_DIS_NFLAGS 10

typedef struct cli_dis_opts {
    const char *addr, *exercise, *site, *app, *log, *remotes, *origin, *listen, *iface, *marking;
    char host[256];
} cli_dis_opts;

/* Fill flags[0 .. CLI_DIS_NFLAGS) with the --dis flags writing into o. */
void cli_dis_flags(cli_dis_opts *o, cli_flag *flags);

/* Check the options and fill *d for a world and vehicle (entities vehicles,
 * `current` the world's current). Returns 0 when --dis was not given (then
 * *enabled is false) or when all is well; CLI_USAGE for a bad or lonely
 * --dis-* option; CLI_BAD_INPUT when the world has no usable origin.
 * w or v may be NULL when the caller loads them later (the pilot's window):
 * then the origin (unless --dis-origin gave it), marking and mass are left
 * for it to fill (o->origin and o->marking say whether they were given). */
int cli_dis_def(const char *cmd, cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v,
                int entities, const double current[3], net_def *d, int *enabled);


/* Print the link's counters (stderr) after a run: "auvsim run: dis: ...". */
void cli_dis_report(const char *cmd, const net_link *l);

#endif
