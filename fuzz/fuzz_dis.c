/* SPDX-License-Identifier: MIT
 * libFuzzer harness: DIS datagrams, read as the link's I/O thread reads
 * them (net_link.c, take_datagram): PDU after PDU with net_pdu_decode until
 * the first fault, each Entity State PDU then taken into world coordinates
 * (PROJ, the bay's origin) and dead-reckoned over the time-out. Checks: a
 * PDU's length is within what is left of the datagram and at least a
 * header; a PDU that decodes encodes and decodes again to the same fields;
 * an entity that is accepted has a finite world position, a rotation that
 * is one, and a dead-reckoned pose that stays finite (and within 10^9 m,
 * drawable as floats) until it is dropped. */
#include "fuzz_common.h"
#include "net.h"

#include <math.h>

static net_geo *geo;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    char err[300];
    const net_origin o = net_origin_bay();
    geo = net_geo_create(&o, err, sizeof err);
    if (!geo) {
        fprintf(stderr, "%s\n", err);
        abort();
    }
    return 0;
}

static void check_rotation(const double r[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double d = 0;
            for (int k = 0; k < 3; k++)
                d += r[3 * k + i] * r[3 * k + j];
            FUZZ_CHECK(isfinite(d) && fabs(d - (i == j)) < 1e-6);
        }
}

/* What take_espdu does with an accepted entity, then its dead reckoning
 * until the time-out drops it. */
static void check_entity(const net_espdu *e)
{
    double ecef[3] = {e->loc[0], e->loc[1], e->loc[2]}, world[3];
    if (net_geo_ecef_to_world(geo, ecef, world) != 0)
        return; /* counted as a bad value */
    double axes[9];
    net_geo_world_axes(geo, axes);
    net_dr d;
    memset(&d, 0, sizeof d);
    const double v[3] = {e->vel[0], e->vel[1], e->vel[2]},
                 a[3] = {e->dr_acc[0], e->dr_acc[1], e->dr_acc[2]};
    for (int k = 0; k < 3; k++) {
        FUZZ_CHECK(isfinite(world[k]));
        d.vel[k] = axes[k] * v[0] + axes[3 + k] * v[1] + axes[6 + k] * v[2];
        d.acc[k] = axes[k] * a[0] + axes[3 + k] * a[1] + axes[6 + k] * a[2];
        d.w[k] = e->dr_angvel[k];
        d.pos[k] = world[k];
    }
    const double ori[3] = {e->ori[0], e->ori[1], e->ori[2]};
    net_geo_orientation_from_dis(geo, ori, d.rot);
    check_rotation(d.rot);
    d.algorithm = e->dr_algorithm >= 1 && e->dr_algorithm <= 9 ? e->dr_algorithm : NET_DRM_FPW;
    for (double t = 0; t <= NET_TIMEOUT_S; t += 1.5) {
        double p[3], rot[9];
        net_dr_at(&d, t, p, rot);
        for (int k = 0; k < 3; k++) /* drawable: within what a float holds, by far */
            FUZZ_CHECK(isfinite(p[k]) && fabs(p[k]) < 1e9);
        check_rotation(rot);
    }
}

/* Encoded again (the fields the encoder sets normalised) and decoded: the
 * same PDU. */
static void check_round_trip(const net_pdu *p)
{
    uint8_t buf[NET_ESPDU_SIZE];
    net_pdu want = *p, back;
    size_t n = 0, used = 0;
    want.h.length = 0;
    if (p->type == NET_PDU_ENTITY_STATE) {
        want.u.es.var_params = 0;
        want.h.family = want.u.es.h.family = NET_FAMILY_ENTITY_INFO;
        want.h.length = want.u.es.h.length = NET_ESPDU_SIZE;
        n = net_espdu_encode(&want.u.es, buf, sizeof buf);
    } else if (p->type == NET_PDU_COLLISION) {
        want.h.family = want.u.col.h.family = NET_FAMILY_ENTITY_INFO;
        want.h.length = want.u.col.h.length = NET_COLLISION_SIZE;
        n = net_collision_encode(&want.u.col, buf, sizeof buf);
    } else if (p->type == NET_PDU_REMOVE_ENTITY) {
        want.h.family = want.u.rm.h.family = NET_FAMILY_SIMULATION_MANAGEMENT;
        want.h.length = want.u.rm.h.length = NET_REMOVE_ENTITY_SIZE;
        n = net_remove_entity_encode(&want.u.rm, buf, sizeof buf);
    }
    FUZZ_CHECK(n == want.h.length);
    FUZZ_CHECK(net_pdu_decode(buf, n, &back, &used) == NET_OK && used == n);
    FUZZ_CHECK(memcmp(&back, &want, sizeof back) == 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > NET_MAX_DATAGRAM)
        return 0; /* the link drops these unread */
    size_t at = 0;
    while (at < size) {
        net_pdu p;
        size_t used = 0;
        net_bad b = net_pdu_decode(data + at, size - at, &p, &used);
        FUZZ_CHECK(b >= NET_OK && b < NET_BAD_COUNT && net_bad_name(b)[0] != '?');
        if (b != NET_OK && b != NET_IGNORED)
            return 0;
        FUZZ_CHECK(used >= NET_HEADER_SIZE && used <= size - at && used == p.h.length);
        at += used;
        if (b == NET_IGNORED)
            continue;
        FUZZ_CHECK(p.h.version >= 5 && p.h.version <= 7);
        check_round_trip(&p);
        if (p.type == NET_PDU_ENTITY_STATE) {
            FUZZ_CHECK(memchr(p.u.es.marking, 0, sizeof p.u.es.marking) != NULL);
            if (!(p.u.es.appearance & NET_APPEARANCE_DEACTIVATED))
                check_entity(&p.u.es);
        }
    }
    return 0;
}
