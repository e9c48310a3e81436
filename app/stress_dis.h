/* SPDX-License-Identifier: MIT
 * `auvsim stress --dis`: a stress campaign's fleet as DIS entities, every
 * vehicle its own (docs/dis.md, "Fleets"). */
#ifndef AUVSIM_STRESS_DIS_H
#define AUVSIM_STRESS_DIS_H

#include "cli_dis.h"
#include "dyn.h"
#include "wld.h"

#include <stdbool.h>

/* The link for a campaign of `vehicles` vehicles: entities SITE:APP:1..N,
 * markings "AUV0001".. (or the --dis-marking text, at most 7 characters,
 * followed by the number). 0 with *link NULL when --dis was not given, 0
 * with the link, or the exit code with the message printed. */
int stress_dis_open(cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v, long vehicles,
                    int verbose, net_link **link);

/* The calling thread after a fleet step, vehicle i at time t: a Collision
 * PDU for each contact that began at this step (a feature in `contacts`,
 * the step's contact set, that `prev_features` did not have: the onsets
 * the stress table counts), then the vehicle's state to the link, which
 * decides whether an Entity State PDU is due. Never blocks. */
void stress_dis_vehicle(net_link *link, int i, double t, const dyn_state *s,
                        const dyn_contact_set *contacts, unsigned prev_features, bool frozen);

#endif
