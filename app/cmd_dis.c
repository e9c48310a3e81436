/* SPDX-License-Identifier: MIT
 * auvsim dis: DIS logs. `dis play F.pcap --dis HOST:PORT` replays a pcap
 * file's datagrams into an exercise with their recorded timing; `dis dump
 * F.pcap` prints every PDU in it, decoded by auvsim's own codec. */
#include "cli_util.h"
#include "net.h"

#include <stdio.h>
#include <string.h>

static const char DIS_USAGE[] =
    "auvsim dis play F.pcap --dis HOST:PORT [--speed X] | auvsim dis dump F.pcap";

typedef struct dump_ctx {
    long pdus, bad;
    double t0;
    bool have_t0;
} dump_ctx;

static void dump_one(void *user, double t, const uint8_t *data, size_t n)
{
    dump_ctx *c = user;
    if (!c->have_t0) {
        c->t0 = t;
        c->have_t0 = true;
    }
    size_t at = 0;
    while (at < n) {
        net_pdu p;
        size_t used;
        net_bad b = net_pdu_decode(data + at, n - at, &p, &used);
        if (b != NET_OK && b != NET_IGNORED) {
            printf("%.6f bad datagram (%s), %zu bytes\n", t - c->t0, net_bad_name(b), n);
            c->bad++;
            return;
        }
        c->pdus++;
        if (p.type == NET_PDU_ENTITY_STATE) {
            const net_espdu *e = &p.u.es;
            printf("%.6f entity-state v%u ex %u ts %.6f id %u:%u:%u type %u.%u.%u.%u.%u.%u.%u "
                   "'%s' loc %.3f %.3f %.3f vel %.3f %.3f %.3f ori %.5f %.5f %.5f drm %u%s\n",
                   t - c->t0, e->h.version, e->h.exercise, net_timestamp_seconds(e->h.timestamp),
                   e->id.site, e->id.app, e->id.entity, e->type.kind, e->type.domain,
                   e->type.country, e->type.category, e->type.subcategory, e->type.specific,
                   e->type.extra, e->marking, e->loc[0], e->loc[1], e->loc[2], e->vel[0],
                   e->vel[1], e->vel[2], e->ori[0], e->ori[1], e->ori[2], e->dr_algorithm,
                   e->appearance & NET_APPEARANCE_DEACTIVATED ? " deactivated" : "");
        } else if (p.type == NET_PDU_COLLISION) {
            const net_collision *k = &p.u.col;
            printf("%.6f collision v%u ex %u ts %.6f issuing %u:%u:%u colliding %u:%u:%u event %u "
                   "mass %.1f at %.3f %.3f %.3f\n",
                   t - c->t0, k->h.version, k->h.exercise, net_timestamp_seconds(k->h.timestamp),
                   k->issuing.site, k->issuing.app, k->issuing.entity, k->colliding.site,
                   k->colliding.app, k->colliding.entity, k->event.entity, k->mass,
                   k->location[0], k->location[1], k->location[2]);
        } else {
            printf("%.6f pdu type %u v%u ex %u, %zu bytes\n", t - c->t0, p.type, p.h.version,
                   p.h.exercise, used);
        }
        at += used;
    }
}

int cmd_dis(int argc, char **argv)
{
    const char *addr = NULL, *speed_s = NULL;
    const cli_flag flags[] = {
        {"--dis", "HOST:PORT", &addr, "play: where to send (a loopback or given address)"},
        {"--speed", "X", &speed_s, "play: X times the recorded pace (default 1; 0 = at once)"},
    };
    const char *pos[2];
    int npos;
    int rc = cli_parse(argc, argv, 1, DIS_USAGE, flags, 2, pos, 2, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (npos != 2 || (strcmp(pos[0], "play") != 0 && strcmp(pos[0], "dump") != 0)) {
        fprintf(stderr, "auvsim dis: expected 'play F.pcap' or 'dump F.pcap'\n");
        cli_print_usage(stderr, DIS_USAGE, flags, 2);
        return CLI_USAGE;
    }
    char err[600];
    if (strcmp(pos[0], "dump") == 0) {
        dump_ctx c = {0, 0, 0, false};
        if (net_pcap_each(pos[1], dump_one, &c, err, sizeof err) < 0) {
            fprintf(stderr, "%s\n", err);
            return CLI_BAD_INPUT;
        }
        fprintf(stderr, "auvsim dis dump: %ld PDUs, %ld bad datagrams\n", c.pdus, c.bad);
        return CLI_OK;
    }
    if (!addr) {
        fprintf(stderr, "auvsim dis play: --dis HOST:PORT is required\n");
        return CLI_USAGE;
    }
    char host[256];
    int port;
    if (net_parse_address(addr, host, sizeof host, &port, err, sizeof err) != 0) {
        fprintf(stderr, "auvsim dis play: --dis: %s\n", err);
        return CLI_USAGE;
    }
    double speed = 1;
    if (speed_s && (cli_double("--speed", speed_s, &speed) || speed < 0)) {
        fprintf(stderr, "auvsim dis play: --speed must be >= 0\n");
        return CLI_USAGE;
    }
    long n = net_pcap_play(pos[1], host, port, speed, err, sizeof err);
    if (n < 0) {
        fprintf(stderr, "auvsim dis play: %s\n", err);
        return CLI_BAD_INPUT;
    }
    printf("auvsim dis play: %ld datagrams sent to %s:%d\n", n, host, port);
    return CLI_OK;
}
