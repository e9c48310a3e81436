/* SPDX-License-Identifier: MIT
 * `auvsim stress --dis`: the campaign's fleet published, one entity per
 * vehicle. Everything here runs on the thread that calls eng_fleet_step,
 * between steps, after the fleet's workers have finished the step: the
 * workers never see the link, and the link only reads the states, so the
 * campaign's digest is the same with or without --dis. */
#include "stress_dis.h"

#include <stdio.h>
#include <string.h>

int stress_dis_open(cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v, long vehicles,
                    int verbose, net_link **link)
{
    *link = NULL;
    if (o->addr && vehicles > NET_MAX_LOCAL) {
        fprintf(stderr, "auvsim stress: --dis: %ld vehicles: an exercise takes at most %d\n",
                vehicles, NET_MAX_LOCAL);
        return CLI_USAGE;
    }
    if (o->addr && o->marking && strlen(o->marking) > 11 - NET_MARKING_DIGITS) {
        fprintf(stderr,
                "auvsim stress: --dis-marking '%s': at most %d characters in a fleet (the "
                "vehicle's %d-digit number follows)\n",
                o->marking, 11 - NET_MARKING_DIGITS, NET_MARKING_DIGITS);
        return CLI_USAGE;
    }
    net_def d;
    int on = 0;
    int rc = cli_dis_def("auvsim stress", o, w, v, (int)vehicles, w->env.current, &d, &on);
    if (rc || !on)
        return rc;
    if (!o->marking)
        d.marking = "AUV";
    d.number_markings = true;
    return cli_dis_open_def("auvsim stress", &d, verbose, link);
}

void stress_dis_vehicle(net_link *link, int i, double t, const dyn_state *s,
                        const dyn_contact_set *contacts, unsigned prev_features, bool frozen)
{
    if (!link)
        return;
    const unsigned fresh = contacts->features & ~prev_features;
    for (int f = 0; f < DYN_FEAT_COUNT && fresh && !frozen; f++) {
        if (!(fresh & (1u << f)))
            continue;
        /* the deepest kept point on that feature stands for the contact */
        for (int k = 0; k < contacts->kept; k++)
            if (contacts->c[k].feature == f) {
                net_link_collision(link, i, t, s, contacts->c[k].point, contacts->c[k].speed);
                break;
            }
    }
    net_link_publish(link, i, t, s, frozen);
}
