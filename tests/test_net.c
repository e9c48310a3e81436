/* SPDX-License-Identifier: MIT
 * net/: the DIS codec, geodesy, dead reckoning and the link on the loopback.
 * The independent decoders (tshark, open-dis) are in test_dis.sh. */
#include "harness.h"
#include "net.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static net_espdu sample_espdu(void)
{
    net_espdu e;
    memset(&e, 0, sizeof e);
    e.h.version = 7;
    e.h.exercise = 3;
    e.h.timestamp = net_timestamp_relative(12.34);
    e.id = (net_entity_id){11, 22, 33};
    e.force = 1;
    e.type = net_auv_type();
    e.alt_type = e.type;
    e.vel[0] = 1.5f, e.vel[1] = -2.25f, e.vel[2] = 0.125f;
    e.loc[0] = -2700000.123456, e.loc[1] = -4300000.5, e.loc[2] = 3800000.25;
    e.ori[0] = 0.5f, e.ori[1] = -0.25f, e.ori[2] = 3.0f;
    e.appearance = NET_APPEARANCE_FROZEN;
    e.dr_algorithm = NET_DRM_RVW;
    e.dr_acc[1] = 0.5f;
    e.dr_angvel[2] = 0.1f;
    e.marking_charset = 1;
    memcpy(e.marking, "NPSAUV", 7);
    return e;
}

static int test_espdu_roundtrip(void)
{
    net_espdu e = sample_espdu();
    uint8_t buf[256];
    size_t n = net_espdu_encode(&e, buf, sizeof buf);
    ENSURE(n == NET_ESPDU_SIZE);
    /* the header as IEEE 1278.1 lays it out */
    ENSURE(buf[0] == 7 && buf[1] == 3 && buf[2] == 1 && buf[3] == 1);
    ENSURE(buf[8] == 0 && buf[9] == 144);
    /* entity id at 12, entity type at 20: kind 1 domain 4 country 225 cat 8 */
    ENSURE(buf[12] == 0 && buf[13] == 11 && buf[17] == 33);
    ENSURE(buf[20] == 1 && buf[21] == 4 && buf[22] == 0 && buf[23] == 225 && buf[24] == 8);
    ENSURE(buf[88] == NET_DRM_RVW); /* dead-reckoning algorithm */
    ENSURE(buf[128] == 1 && memcmp(buf + 129, "NPSAUV", 6) == 0);
    net_pdu p;
    size_t used;
    ENSURE(net_pdu_decode(buf, n, &p, &used) == NET_OK);
    ENSURE(used == n && p.type == NET_PDU_ENTITY_STATE);
    const net_espdu *d = &p.u.es;
    ENSURE(d->id.site == 11 && d->id.app == 22 && d->id.entity == 33);
    ENSURE(d->type.category == NET_CATEGORY_UUV && d->type.country == 225);
    ENSURE(d->loc[0] == e.loc[0] && d->loc[1] == e.loc[1] && d->loc[2] == e.loc[2]);
    ENSURE(d->vel[1] == e.vel[1] && d->ori[2] == e.ori[2] && d->dr_angvel[2] == e.dr_angvel[2]);
    ENSURE(d->appearance == NET_APPEARANCE_FROZEN && strcmp(d->marking, "NPSAUV") == 0);
    ENSURE_NEAR(net_timestamp_seconds(d->h.timestamp), 12.34, 2e-6);
    /* versions 5 and 6 carry the same layout */
    buf[0] = 5;
    ENSURE(net_pdu_decode(buf, n, &p, &used) == NET_OK && p.u.es.h.version == 5);
    return 0;
}

static int test_collision_remove_roundtrip(void)
{
    net_collision c;
    memset(&c, 0, sizeof c);
    c.h.version = 7;
    c.h.exercise = 1;
    c.issuing = (net_entity_id){1, 2, 3};
    c.event = (net_entity_id){1, 2, 9};
    c.vel[0] = 1.0f;
    c.mass = 5443.0f;
    c.location[0] = 2.6f;
    uint8_t buf[64];
    size_t n = net_collision_encode(&c, buf, sizeof buf);
    ENSURE(n == NET_COLLISION_SIZE && buf[2] == NET_PDU_COLLISION);
    net_pdu p;
    size_t used;
    ENSURE(net_pdu_decode(buf, n, &p, &used) == NET_OK);
    ENSURE(p.u.col.issuing.entity == 3 && p.u.col.event.entity == 9);
    ENSURE(p.u.col.mass == 5443.0f && p.u.col.location[0] == 2.6f);
    net_remove_entity r;
    memset(&r, 0, sizeof r);
    r.h.version = 7;
    r.originating = (net_entity_id){1, 2, 0};
    r.receiving = (net_entity_id){0xffff, 0xffff, 0xffff};
    r.request_id = 77;
    n = net_remove_entity_encode(&r, buf, sizeof buf);
    ENSURE(n == NET_REMOVE_ENTITY_SIZE && buf[3] == NET_FAMILY_SIMULATION_MANAGEMENT);
    ENSURE(net_pdu_decode(buf, n, &p, &used) == NET_OK && p.u.rm.request_id == 77);
    return 0;
}

/* Every kind of bad datagram is named, and none is read past its end
 * (ASan checks the last part on heap copies of exactly n bytes). */
static int test_bad_datagrams(void)
{
    net_espdu e = sample_espdu();
    uint8_t good[NET_ESPDU_SIZE];
    net_espdu_encode(&e, good, sizeof good);
    net_pdu p;
    size_t used;
    ENSURE(net_pdu_decode(good, 0, &p, &used) == NET_BAD_SHORT);
    ENSURE(net_pdu_decode(good, 11, &p, &used) == NET_BAD_SHORT);
    ENSURE(net_pdu_decode(good, 100, &p, &used) == NET_BAD_TRUNCATED);
    uint8_t b[NET_ESPDU_SIZE + 32];
    memcpy(b, good, sizeof good);
    b[0] = 4;
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_VERSION);
    b[0] = 8;
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_VERSION);
    memcpy(b, good, sizeof good);
    b[9] = 100; /* an ESPDU claiming 100 bytes */
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_LENGTH);
    memcpy(b, good, sizeof good);
    b[19] = 2; /* two variable parameter records that are not there */
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_LENGTH);
    memcpy(b, good, sizeof good);
    memset(b + 48, 0xff, 8); /* location x: NaN */
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_VALUE);
    /* finite but absurd: 2e5 m/s, then 2e5 m/s^2 (dead-reckoned, past a float) */
    net_espdu fast = e;
    fast.vel[0] = 2e5f;
    net_espdu_encode(&fast, b, sizeof good);
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_VALUE);
    fast = e;
    fast.dr_acc[2] = -2e5f;
    net_espdu_encode(&fast, b, sizeof good);
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_BAD_VALUE);
    fast.dr_acc[2] = -9e4f; /* within the bound */
    net_espdu_encode(&fast, b, sizeof good);
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_OK);
    memcpy(b, good, sizeof good);
    b[2] = 2; /* a Fire PDU: well formed, not used */
    ENSURE(net_pdu_decode(b, sizeof good, &p, &used) == NET_IGNORED && used == sizeof good);
    /* garbage: random bytes of random lengths never crash and are never
     * taken for an entity with a bad length */
    uint64_t rng = 42;
    for (int k = 0; k < 20000; k++) {
        size_t n = (size_t)(rng % 300);
        uint8_t *g = malloc(n ? n : 1);
        for (size_t i = 0; i < n; i++) {
            rng = rng * 6364136223846793005ull + 1442695040888963407ull;
            g[i] = (uint8_t)(rng >> 56);
        }
        if (k % 3 == 0 && n >= 12) { /* plausible headers, garbage bodies */
            g[0] = (uint8_t)(5 + k % 3);
            g[2] = 1;
            g[8] = (uint8_t)(n >> 8);
            g[9] = (uint8_t)n;
        }
        net_bad r = net_pdu_decode(g, n, &p, &used);
        ENSURE(r < NET_BAD_COUNT);
        if (r == NET_OK)
            ENSURE(used <= n && used >= NET_HEADER_SIZE);
        free(g);
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    }
    return 0;
}

/* PROJ's answers checked against values fixed by the WGS84 definition. */
static int test_geodesy(void)
{
    char err[256];
    net_origin o = {0, 0, 0, "", NET_HEIGHT_ELLIPSOID};
    net_geo *g = net_geo_create(&o, err, sizeof err);
    ENSURE(g);
    double w[3] = {0, 0, 0}, e[3];
    ENSURE(net_geo_world_to_ecef(g, w, e) == 0);
    ENSURE_NEAR(e[0], 6378137.0, 1e-6); /* the semi-major axis */
    ENSURE_NEAR(e[1], 0, 1e-6);
    ENSURE_NEAR(e[2], 0, 1e-6);
    w[2] = -100; /* 100 m up: along +x */
    ENSURE(net_geo_world_to_ecef(g, w, e) == 0);
    ENSURE_NEAR(e[0], 6378237.0, 1e-6);
    w[2] = 0;
    w[1] = 10; /* 10 m east: along +y */
    ENSURE(net_geo_world_to_ecef(g, w, e) == 0);
    ENSURE_NEAR(e[1], 10, 1e-6);
    /* level, heading north at (0, 0): the body x axis is ECEF +z */
    double r[9], ori[3];
    net_rot_from_euler(0, 0, 0, r);
    net_geo_orientation_to_dis(g, r, ori);
    ENSURE_NEAR(ori[1], -DYN_PI / 2, 1e-9); /* theta: x axis pitched up to +z */
    net_geo_destroy(g);

    /* Round trips at the bay's origin: position and attitude. */
    o = net_origin_bay();
    g = net_geo_create(&o, err, sizeof err);
    ENSURE(g);
    const double pts[3][3] = {{0, 0, 0}, {2500, 3000, 201}, {-13365, -69000, 3178}};
    for (int k = 0; k < 3; k++) {
        double back[3];
        ENSURE(net_geo_world_to_ecef(g, pts[k], e) == 0);
        ENSURE(net_geo_ecef_to_world(g, e, back) == 0);
        for (int i = 0; i < 3; i++)
            ENSURE_NEAR(back[i], pts[k][i], 1e-6);
    }
    /* the origin's ECEF is on the ellipsoid: |r| between the axes */
    ENSURE(net_geo_world_to_ecef(g, pts[0], e) == 0);
    const double rad = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    ENSURE(rad > 6356752.3 && rad < 6378137.0);
    ENSURE(e[0] < 0 && e[1] < 0 && e[2] > 0); /* western, northern hemisphere */
    for (double psi = -3; psi < 3.2; psi += 0.7)
        for (double th = -1.2; th < 1.3; th += 0.6) {
            double rb[9], ori2[3], back[9];
            net_rot_from_euler(0.3, th, psi, rb);
            net_geo_orientation_to_dis(g, rb, ori2);
            net_geo_orientation_from_dis(g, ori2, back);
            ENSURE(net_rot_angle_between(rb, back) < 1e-9);
        }
    net_geo_destroy(g);
    return 0;
}

/* Sea level is the geoid: at the bay's origin the world's z = 0 is the
 * EGM96 geoid, N = -33.97 m there (PROJ's egm96_15.gtx; test_dis.sh checks
 * it against the cs2cs program), and something 300 m above sea level is
 * 300 m above the world's z = 0 for a receiver too. */
static int test_geoid(void)
{
    char err[300];
    double n = 0;
    ENSURE(net_geoid_undulation(36.79, -121.90, &n, err, sizeof err) == 0);
    ENSURE(n > -34.5 && n < -33.5);
    net_origin msl = net_origin_bay();
    net_geo *g = net_geo_create(&msl, err, sizeof err);
    ENSURE(g);
    double got = 0;
    ENSURE(net_geo_geoid(g, &got, NULL, 0) == NET_GEOID_APPLIED);
    ENSURE_NEAR(got, n, 1e-9);
    /* the same place through an ellipsoidal origin at h = N */
    net_origin ell = msl;
    ell.height_ref = NET_HEIGHT_ELLIPSOID;
    ell.h = n;
    net_geo *ge = net_geo_create(&ell, err, sizeof err);
    ENSURE(ge);
    ENSURE(net_geo_geoid(ge, NULL, NULL, 0) == NET_GEOID_NOT_ASKED);
    const double air[3] = {100, -200, -300}; /* 300 m above sea level */
    double e1[3], e2[3], back[3];
    ENSURE(net_geo_world_to_ecef(g, air, e1) == 0);
    ENSURE(net_geo_world_to_ecef(ge, air, e2) == 0);
    for (int i = 0; i < 3; i++)
        ENSURE_NEAR(e1[i], e2[i], 1e-6);
    ENSURE(net_geo_ecef_to_world(g, e1, back) == 0);
    ENSURE_NEAR(back[2], -300, 1e-6);
    /* an ellipsoidal origin at h = 0 sees it N higher */
    ell.h = 0;
    net_geo *g0 = net_geo_create(&ell, err, sizeof err);
    ENSURE(g0);
    ENSURE(net_geo_ecef_to_world(g0, e1, back) == 0);
    ENSURE_NEAR(back[2], -300 - n, 1e-6);
    net_geo_destroy(g0);
    net_geo_destroy(ge);
    net_geo_destroy(g);
    return 0;
}

static int test_origin_from_grid(void)
{
    ter_grid gr;
    ENSURE(ter_grid_create(&gr, 11, 21, 100, 100) == TER_OK);
    net_origin o;
    char err[300];
    ENSURE(net_origin_from_grid(&gr, &o, err, sizeof err) == -1 && strstr(err, "--dis-origin"));
    gr.geo.crs = TER_CRS_GEOGRAPHIC;
    gr.geo.east0 = -122.0;
    gr.geo.north0 = 36.5;
    gr.geo.step_e = 0.001;
    gr.geo.step_n = 0.001;
    snprintf(gr.geo.name, sizeof gr.geo.name, "geographic lon/lat");
    ENSURE(net_origin_from_grid(&gr, &o, err, sizeof err) == 0);
    ENSURE_NEAR(o.lon, -122.0 + 5 * 0.001, 1e-9); /* the centre post */
    ENSURE_NEAR(o.lat, 36.5 + 10 * 0.001, 1e-9);
    /* a projected grid through its CRS: UTM zone 10N */
    gr.geo.crs = TER_CRS_PROJECTED;
    gr.geo.east0 = 600000 - 500;
    gr.geo.north0 = 4070000 - 1000;
    gr.geo.step_e = 100;
    gr.geo.step_n = 100;
    snprintf(gr.geo.name, sizeof gr.geo.name, "EPSG:32610 WGS 84 / UTM zone 10N");
    ENSURE(net_origin_from_grid(&gr, &o, err, sizeof err) == 0);
    ENSURE(o.lat > 36.7 && o.lat < 36.8 && o.lon > -121.9 && o.lon < -121.8);
    snprintf(gr.geo.name, sizeof gr.geo.name, "projected");
    ENSURE(net_origin_from_grid(&gr, &o, err, sizeof err) == -1);
    ter_grid_free(&gr);
    return 0;
}

static int test_dead_reckoning(void)
{
    net_dr d;
    memset(&d, 0, sizeof d);
    d.algorithm = NET_DRM_RVW;
    d.vel[0] = 2;
    d.acc[1] = 1;
    net_rot_from_euler(0, 0, 0, d.rot);
    d.w[2] = 0.1; /* yawing at 0.1 rad/s */
    double p[3], r[9];
    net_dr_at(&d, 2.0, p, r);
    ENSURE_NEAR(p[0], 4, 1e-12);
    ENSURE_NEAR(p[1], 2, 1e-12); /* 0.5 a t^2 */
    double phi, theta, psi;
    net_rot_to_euler(r, &phi, &theta, &psi);
    ENSURE_NEAR(psi, 0.2, 1e-12);
    d.algorithm = NET_DRM_FPW;
    net_dr_at(&d, 2.0, p, r);
    ENSURE_NEAR(p[1], 0, 1e-12);
    net_rot_to_euler(r, &phi, &theta, &psi);
    ENSURE_NEAR(psi, 0, 1e-12);
    /* thresholds: 1 m, 3 deg, and the 5 s heartbeat */
    double truth[3] = {4.9, 0, 0}, rt[9];
    net_rot_from_euler(0, 0, 0, rt);
    d.algorithm = NET_DRM_FPW;
    ENSURE(!net_dr_needs_update(&d, 2.0, truth, rt, 0));
    truth[0] = 5.01;
    ENSURE(net_dr_needs_update(&d, 2.0, truth, rt, 0));
    truth[0] = 4;
    net_rot_from_euler(0, 0, 2.9 * DYN_DEG, rt);
    ENSURE(!net_dr_needs_update(&d, 2.0, truth, rt, 0));
    net_rot_from_euler(0, 3.1 * DYN_DEG, 0, rt);
    ENSURE(net_dr_needs_update(&d, 2.0, truth, rt, 0));
    net_rot_from_euler(0, 0, 0, rt);
    truth[0] = 10;
    ENSURE(!net_dr_needs_update(&d, 5.0, truth, rt, 0.01));
    ENSURE(net_dr_needs_update(&d, 5.0, truth, rt, 0.0));
    return 0;
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static int free_port(void)
{
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, (struct sockaddr *)&a, sizeof a);
    socklen_t l = sizeof a;
    getsockname(fd, (struct sockaddr *)&a, &l);
    close(fd);
    return ntohs(a.sin_port);
}

/* Two links in one multicast exercise on the loopback: each sees the
 * other's entities (a fleet of three), not its own; a flood of garbage is
 * counted and dropped; leaving removes the entities at once. */
static int test_link_loopback(void)
{
    const int port = free_port();
    net_def a = net_default_def();
    a.host = "239.255.42.99";
    a.port = port;
    a.app = 101;
    a.entities = 3;
    a.marking = "FLEET";
    net_def b = a;
    b.app = 202;
    b.entities = 1;
    b.marking = "OTHER";
    char err[300];
    net_link *la = net_link_create(&a, err, sizeof err);
    if (!la)
        fprintf(stderr, "%s\n", err);
    ENSURE(la);
    net_link *lb = net_link_create(&b, err, sizeof err);
    ENSURE(lb);
    dyn_state s = dyn_state_zero();
    for (int i = 0; i < 3; i++) {
        s.pos[0] = 10.0 * i;
        s.nu[0] = 1.5;
        net_link_publish(la, i, 0.0, &s, false);
    }
    s.pos[0] = -50;
    net_link_publish(lb, 0, 0.0, &s, false);
    /* garbage into the same group */
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct in_addr ifa;
    inet_pton(AF_INET, "127.0.0.1", &ifa);
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &ifa, sizeof ifa);
    struct sockaddr_in to;
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_port = htons((uint16_t)port);
    inet_pton(AF_INET, "239.255.42.99", &to.sin_addr);
    uint8_t junk[200];
    for (int k = 0; k < 200; k++) {
        for (int i = 0; i < 200; i++)
            junk[i] = (uint8_t)(k * 31 + i * 7);
        junk[0] = (uint8_t)(k % 9);
        sendto(fd, junk, (size_t)(k % 200), 0, (struct sockaddr *)&to, sizeof to);
    }
    close(fd);
    net_remote r[8];
    int na = 0, nb = 0;
    for (int k = 0; k < 400 && (na < 1 || nb < 3); k++) {
        sleep_ms(5);
        na = net_link_remotes(la, r, 8);
        nb = net_link_remotes(lb, r, 8);
    }
    ENSURE(na == 1);
    ENSURE(nb == 3);
    int seen = 0;
    for (int i = 0; i < nb; i++) {
        ENSURE(r[i].id.app == 101 && strcmp(r[i].marking, "FLEET") == 0);
        ENSURE(r[i].type.domain == NET_DOMAIN_SUBSURFACE);
        ENSURE_NEAR(r[i].dr.pos[0], 10.0 * (r[i].id.entity - 1), 1e-6);
        ENSURE_NEAR(r[i].dr.vel[0], 1.5, 1e-5);
        seen |= 1 << r[i].id.entity;
    }
    ENSURE(seen == 0xe);
    for (int k = 0; k < 400 && net_link_stats(la).bad_total < 190; k++)
        sleep_ms(5);
    net_stats sa = net_link_stats(la);
    ENSURE(sa.own == 3);           /* its own looped-back PDUs, not entities */
    ENSURE(sa.bad_total >= 190);   /* the flood (a few may be lost by the kernel) */
    ENSURE(sa.bad[NET_BAD_SHORT] > 0 && sa.bad[NET_BAD_VERSION] > 0);
    ENSURE(net_link_destroy(la, err, sizeof err) == 0);
    for (int k = 0; k < 200 && nb > 0; k++) {
        sleep_ms(5);
        nb = net_link_remotes(lb, r, 8);
    }
    ENSURE(nb == 0);
    ENSURE(net_link_stats(lb).deactivated == 3);
    ENSURE(net_link_destroy(lb, err, sizeof err) == 0);
    return 0;
}

/* The count sent once it reached `want` (or after 2 s), and 50 ms more:
 * the I/O thread works on its own time. */
static uint64_t wait_sent(net_link *l, uint64_t want)
{
    for (int k = 0; k < 400 && net_link_stats(l).sent < want; k++)
        sleep_ms(5);
    sleep_ms(50);
    return net_link_stats(l).sent;
}

static void count_pdu(void *user, double t, const uint8_t *data, size_t n)
{
    (void)t;
    net_pdu p;
    size_t used;
    if (net_pdu_decode(data, n, &p, &used) == NET_OK && p.type == NET_PDU_ENTITY_STATE)
        (*(long *)user)++;
}

/* The sender's decisions: first state, nothing while the receivers' dead
 * reckoning holds, a PDU when the turn passes 3 deg, the heartbeat. */
static int test_publish_decisions(void)
{
    const int port = free_port();
    net_def d = net_default_def();
    d.host = "127.0.0.1";
    d.port = port;
    d.receive = false;
    char err[300];
    char path[512];
    snprintf(path, sizeof path, "%s/pub.pcap", test_tmp_dir());
    d.log_path = path;
    net_link *l = net_link_create(&d, err, sizeof err);
    ENSURE(l);
    dyn_state s = dyn_state_zero();
    s.nu[0] = 2.0; /* straight at 2 m/s for 4 s: one PDU */
    for (int n = 0; n <= 400; n++) {
        s.pos[0] = 2.0 * n * 0.01;
        net_link_publish(l, 0, n * 0.01, &s, false);
    }
    ENSURE(wait_sent(l, 1) == 1);
    /* to 10 s: the heartbeat at 5 s */
    for (int n = 401; n <= 1000; n++) {
        s.pos[0] = 2.0 * n * 0.01;
        net_link_publish(l, 0, n * 0.01, &s, false);
    }
    ENSURE(wait_sent(l, 3) == 3); /* t = 0, 5, 10 */
    ENSURE(net_link_destroy(l, err, sizeof err) == 0);
    /* the log holds the three and the deactivation */
    long count = 0;
    ENSURE(net_pcap_each(path, count_pdu, &count, err, sizeof err) == 4);
    ENSURE(count == 4);
    return 0;
}

const test_case test_net_cases[] = {
    {"espdu_roundtrip", test_espdu_roundtrip},
    {"collision_remove_roundtrip", test_collision_remove_roundtrip},
    {"bad_datagrams", test_bad_datagrams},
    {"geodesy", test_geodesy},
    {"geoid", test_geoid},
    {"origin_from_grid", test_origin_from_grid},
    {"dead_reckoning", test_dead_reckoning},
    {"publish_decisions", test_publish_decisions},
    {"link_loopback", test_link_loopback},
    {NULL, NULL},
};
