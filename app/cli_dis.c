/* SPDX-License-Identifier: MIT
 * The --dis options (shared/docs/interfaces.md, "Networked simulation"). */
#include "cli_dis.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void cli_dis_flags(cli_dis_opts *o, cli_flag *f)
{
    memset(o, 0, sizeof *o);
    const cli_flag flags[CLI_DIS_NFLAGS] = {
        {"--dis", "HOST:PORT", &o->addr,
         "join a DIS exercise (IEEE 1278.1-2012 v7, UDP): a unicast, broadcast or multicast "
         "address, e.g. 127.0.0.1:3000 or 239.1.2.3:3000 (default off: nothing is sent)"},
        {"--dis-exercise", "N", &o->exercise, "DIS exercise id, 1..255 (default 1)"},
        {"--dis-site", "N", &o->site, "DIS site id, 1..65534 (default 1)"},
        {"--dis-app", "N", &o->app,
         "DIS application id, 1..65534 (default: derived from the process id, so that two "
         "auvsim processes differ)"},
        {"--dis-log", "F.pcap", &o->log, "write every PDU sent and received to a pcap file"},
        {"--dis-remotes", "F.csv", &o->remotes,
         "write the other entities as dead-reckoned here, every 0.1 s (CSV)"},
        {"--dis-origin", "LAT,LON[,H]", &o->origin,
         "the world's geodetic origin (WGS84 degrees; metres above mean sea level, the EGM96 "
         "geoid), overriding the world's own"},
        {"--dis-listen", "PORT", &o->listen,
         "listen on this port instead of the exercise's (two processes on one unicast host)"},
        {"--dis-interface", "ADDR", &o->iface,
         "multicast: the interface's address (default 127.0.0.1, the loopback)"},
        {"--dis-marking", "TEXT", &o->marking,
         "the entity marking, up to 11 ASCII characters (default: the vehicle's name)"},
        {"--dis-rate", "N", &o->rate,
         "at most N PDUs a second of wall time (default 10000; 0: no cap); what is over it "
         "waits, and is counted as 'queue full' when the queue is full"},
    };
    memcpy(f, flags, sizeof flags);
}

static int int_opt(const char *cmd, const char *flag, const char *text, long lo, long hi,
                   int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (end == text || *end || v < lo || v > hi) {
        fprintf(stderr, "%s: %s '%s': use an integer %ld to %ld\n", cmd, flag, text, lo, hi);
        return -1;
    }
    *out = (int)v;
    return 0;
}

static int parse_origin(const char *cmd, const char *text, net_origin *o)
{
    double v[3] = {0, 0, 0};
    if (cli_doubles(text, v, 2, 3) < 0 || fabs(v[0]) > 90 || fabs(v[1]) > 180) {
        fprintf(stderr, "%s: --dis-origin '%s': expected LAT,LON[,H] (degrees -90..90, "
                        "-180..180, metres)\n",
                cmd, text);
        return -1;
    }
    o->lat = v[0];
    o->lon = v[1];
    o->h = v[2];
    snprintf(o->source, sizeof o->source, "--dis-origin %.6f, %.6f, %.1f m above sea level", v[0],
             v[1], v[2]);
    o->height_ref = NET_HEIGHT_MSL;
    return 0;
}

int cli_dis_def(const char *cmd, cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v,
                int entities, const double current[3], net_def *d, int *enabled)
{
    *enabled = 0;
    if (!o->addr) {
        const char *lonely = o->exercise ? "--dis-exercise" : o->site ? "--dis-site"
                             : o->app ? "--dis-app" : o->log ? "--dis-log"
                             : o->remotes ? "--dis-remotes" : o->origin ? "--dis-origin"
                             : o->listen ? "--dis-listen" : o->iface ? "--dis-interface"
                             : o->marking ? "--dis-marking" : o->rate ? "--dis-rate" : NULL;
        if (lonely) {
            fprintf(stderr, "%s: %s needs --dis HOST:PORT\n", cmd, lonely);
            return CLI_USAGE;
        }
        return 0;
    }
    *d = net_default_def();
    char err[300];
    if (net_parse_address(o->addr, o->host, sizeof o->host, &d->port, err, sizeof err) != 0) {
        fprintf(stderr, "%s: --dis: %s\n", cmd, err);
        return CLI_USAGE;
    }
    d->host = o->host;
    d->app = 1 + (int)(getpid() % 65000);
    if ((o->exercise && int_opt(cmd, "--dis-exercise", o->exercise, 1, 255, &d->exercise)) ||
        (o->site && int_opt(cmd, "--dis-site", o->site, 1, 65534, &d->site)) ||
        (o->app && int_opt(cmd, "--dis-app", o->app, 1, 65534, &d->app)) ||
        (o->listen && int_opt(cmd, "--dis-listen", o->listen, 1, 65535, &d->listen_port)))
        return CLI_USAGE;
    if (o->rate) {
        double r = 0;
        if (cli_double("--dis-rate", o->rate, &r) || !(r >= 0) || r > 1e7) {
            fprintf(stderr, "%s: --dis-rate '%s': PDUs a second, 0 (no cap) to 1e7\n", cmd,
                    o->rate);
            return CLI_USAGE;
        }
        d->max_rate = r;
    }
    if (o->marking) {
        for (const char *c = o->marking; *c; c++)
            if (*c < 32 || *c > 126) {
                fprintf(stderr, "%s: --dis-marking: ASCII characters only\n", cmd);
                return CLI_USAGE;
            }
        if (strlen(o->marking) > 11) {
            fprintf(stderr, "%s: --dis-marking '%s': at most 11 characters\n", cmd, o->marking);
            return CLI_USAGE;
        }
        d->marking = o->marking;
    } else {
        d->marking = v ? (v->name[0] ? v->name : "NPS AUV II") : NULL;
    }
    if (o->origin) {
        if (parse_origin(cmd, o->origin, &d->origin) != 0)
            return CLI_USAGE;
    } else if (w && net_origin_for_world(w->name, w->has_grid ? &w->grid : NULL, &d->origin, err,
                                         sizeof err) != 0) {
        fprintf(stderr, "%s: --dis: %s\n", cmd, err);
        return CLI_BAD_INPUT;
    }
    d->iface = o->iface;
    d->log_path = o->log;
    d->remotes_path = o->remotes;
    d->entities = entities;
    d->mass = v ? v->mass : 0;
    if (current)
        memcpy(d->current, current, sizeof d->current);
    *enabled = 1;
    return 0;
}

void cli_dis_report(const char *cmd, const net_link *l)
{
    net_stats s = net_link_stats(l);
    char buf[600];
    net_stats_format(&s, buf, sizeof buf);
    fprintf(stderr, "%s: dis: %s\n", cmd, buf);
}

int cli_dis_open(const char *cmd, cli_dis_opts *o, const wld_world *w, const dyn_vehicle *v,
                 int entities, const double current[3], int verbose, net_link **link)
{
    *link = NULL;
    net_def nd;
    int on = 0;
    int rc = cli_dis_def(cmd, o, w, v, entities, current, &nd, &on);
    if (rc || !on)
        return rc;
    return cli_dis_open_def(cmd, &nd, verbose, link);
}

int cli_dis_open_def(const char *cmd, const net_def *def, int verbose, net_link **link)
{
    const net_def nd = *def;
    const int entities = nd.entities;
    char err[600];
    *link = net_link_create(&nd, err, sizeof err);
    if (!*link) {
        fprintf(stderr, "%s: %s\n", cmd, err);
        return CLI_BAD_INPUT;
    }
    char warn[400];
    if (net_link_geoid_warning(*link, warn, sizeof warn))
        fprintf(stderr, "%s: dis: %s\n", cmd, warn);
    if (verbose) {
        double n = 0;
        const net_geoid_state gs = net_link_geoid(*link, &n, NULL, 0);
        fprintf(stderr, "%s: dis: %s:%d exercise %d, entities %d:%d:1..%d, origin %s; %s %.3f m\n",
                cmd, nd.host, nd.port, nd.exercise, nd.site, nd.app, entities, nd.origin.source,
                gs == NET_GEOID_APPLIED ? "sea level is the EGM96 geoid, undulation"
                                        : "heights above the ellipsoid, undulation taken as",
                n);
    }
    return 0;
}

void cli_dis_publish(net_link *link, double t, const dyn_state *states, int count,
                     const uint8_t *frozen)
{
    if (!link)
        return;
    for (int i = 0; i < count; i++)
        net_link_publish(link, i, t, &states[i], frozen && frozen[i]);
}

int cli_dis_close(const char *cmd, net_link *link)
{
    if (!link)
        return 0;
    net_link_stop(link);
    cli_dis_report(cmd, link);
    char err[600] = "";
    if (net_link_destroy(link, err, sizeof err) != 0) {
        fprintf(stderr, "%s: %s\n", cmd, err[0] ? err : "dis: the log could not be written");
        return -1;
    }
    return 0;
}

int cli_contact_onsets(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                       unsigned *prev_features, dyn_contact_set *set,
                       const dyn_contact *out[DYN_FEAT_COUNT])
{
    dyn_contacts_find(v, s, env, set);
    const unsigned fresh = set->features & ~*prev_features;
    *prev_features = set->features;
    int n = 0;
    for (int f = 0; f < DYN_FEAT_COUNT && fresh; f++) {
        if (!(fresh & (1u << f)))
            continue;
        /* The deepest kept point on that feature stands for the contact. */
        for (int k = 0; k < set->kept; k++)
            if (set->c[k].feature == f) {
                out[n++] = &set->c[k];
                break;
            }
    }
    return n;
}

void cli_dis_collisions(net_link *link, int index, double t, const dyn_state *s,
                        const dyn_contact *const *onsets, int count)
{
    for (int k = 0; k < count && link; k++)
        net_link_collision(link, index, t, s, onsets[k]->point, onsets[k]->speed);
}
