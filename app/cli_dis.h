/* SPDX-License-Identifier: MIT
 * The --dis options shared by run, mission and pilot: flags, checks, the
 * net_def they make, and the link's life in a headless command (docs/dis.md). */
#ifndef AUVSIM_CLI_DIS_H
#define AUVSIM_CLI_DIS_H

#include "cli_util.h"
#include "net.h"
#include "wld.h"

#define CLI_DIS_NFLAGS 11

typedef struct cli_dis_opts {
    const char *addr, *exercise, *site, *app, *log, *remotes, *origin, *listen, *iface, *marking,
        *rate;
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

/* A headless command's link (run, mission): cli_dis_def for a loaded world
 * and vehicle, then the link opened. 0 with *link NULL when --dis was not
 * given, 0 with the link, or the exit code with the message printed. With
 * verbose, the exercise, entity ids and origin on stderr. */
int cli_dis_open(const char *cmd, cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v,
                 int entities, const double current[3], int verbose, net_link **link);
/* The same from a net_def the caller made with cli_dis_def and adjusted
 * (a fleet's numbered markings): the link opened, the geoid warning said,
 * with verbose the exercise. 0 or the exit code with the message printed. */
int cli_dis_open_def(const char *cmd, const net_def *def, int verbose, net_link **link);
/* The dynamics thread, after each step: every vehicle of a fleet (states
 * [0, count), frozen flags or NULL) to the link, entity i + 1 for vehicle
 * i; the link decides what is due and never blocks. link NULL: nothing. */
void cli_dis_publish(net_link *link, double t, const dyn_state *states, int count,
                     const uint8_t *frozen);
/* The contacts that began at this step (a feature touched now and not at
 * the step before, *prev_features the bits of the step before, updated):
 * out[k] the deepest kept point on each, in feature order; returns their
 * count. Collision PDUs and contact events (run's --events) are the same
 * onsets. `set` receives the step's contacts. */
int cli_contact_onsets(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                       unsigned *prev_features, dyn_contact_set *set,
                       const dyn_contact *out[DYN_FEAT_COUNT]);
/* A mission's or run's vehicle `index`: a Collision PDU for every onset. */
void cli_dis_collisions(net_link *link, int index, double t, const dyn_state *s,
                        const dyn_contact *const *onsets, int count);

/* Leave the exercise (the deactivation PDUs), print the counters, close
 * the log. 0, or -1 with the message printed when the log failed. NULL: 0. */
int cli_dis_close(const char *cmd, net_link *link);

#endif
