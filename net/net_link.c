/* SPDX-License-Identifier: MIT
 * The DIS link: one non-blocking UDP socket and the I/O thread that alone
 * uses it.
 *
 *   dynamics thread --(SPSC ring of states due)--> I/O thread --> socket
 *   socket --> I/O thread --(triple buffer of remote tables)--> render thread
 *
 * The decision to send is taken on the dynamics thread from sim time alone
 * (first state, 5 s heartbeat, the receivers' dead reckoning off by more
 * than 1 m or 3 deg), so the PDUs a run sends are a function of the run, not
 * of the host's speed. That decision is cheap arithmetic in world
 * coordinates (the world-to-ECEF map is affine, so extrapolating in either
 * frame is the same); the conversion to ECEF through PROJ, the encoding, the
 * socket and the log are the I/O thread's. Nothing the network brings ever
 * reaches the dynamics: incoming PDUs only fill the remote table. */
#define _GNU_SOURCE
#include "net.h"
#include "net_internal.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define OUT_RING 8192 /* a power of two */

typedef enum out_kind { OUT_STATE, OUT_COLLISION } out_kind;

typedef struct out_msg {
    out_kind kind;
    int index;
    double t;
    net_dr dr;       /* world frame, t0 = t */
    bool frozen;
    double point_body[3];
    double speed;
} out_msg;

/* What the dynamics thread keeps per published vehicle. */
typedef struct pub_state {
    bool sent;
    double last_sent_t;
    net_dr dr;        /* what the receivers extrapolate */
    bool have_prev;
    double prev_t, prev_vel[3];
    bool was_frozen;
    unsigned seen_joins; /* the link's `joins` when this vehicle last sent */
} pub_state;

/* What the I/O thread keeps per published vehicle: its last PDU, for the
 * deactivation at the end. */
typedef struct last_sent {
    bool valid;
    net_espdu pdu;
} last_sent;

typedef struct remote_table {
    int count;
    net_remote r[NET_MAX_REMOTES];
} remote_table;

struct net_link {
    net_def def;
    char host[256];
    char marking[12];
    char log_path[4096], remotes_path[4096];
    net_geo *geo;
    int fd;
    struct sockaddr_in dest, local;

    /* out ring: producer = dynamics thread, consumer = I/O thread */
    out_msg *ring;
    _Alignas(64) _Atomic uint32_t head;
    _Alignas(64) _Atomic uint32_t tail;
    pub_state *pub;
    uint16_t event_number; /* dynamics thread: collision event ids */
    /* Counted up by the I/O thread when an entity it did not know joins:
     * every vehicle then sends at once, so that the newcomer need not wait
     * up to a heartbeat to see us. */
    _Atomic unsigned joins;

    /* I/O thread state */
    last_sent *last;
    remote_table table;   /* the I/O thread's working copy */
    remote_table *tb;     /* three published slots */
    _Atomic unsigned middle;
    unsigned back, front;
    bool reader_has;
    double next_csv;
    net_pcap_writer *pcap;
    FILE *remotes_csv;
    char remotes_tmp[4200];
    bool write_failed;

    double tokens, tokens_t; /* I/O thread: the rate cap's bucket */

    pthread_t thread;
    _Atomic int quit;
    bool started, stopped;

    _Atomic uint64_t st_sent, st_received, st_own, st_ignored, st_full, st_send_err, st_queue_full,
        st_col_sent, st_col_recv, st_timed_out, st_deactivated, st_bad_total, st_exit_dropped;
    _Atomic uint64_t st_bad[NET_BAD_COUNT];
};

#define TB_FRESH 4u

double net_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void bump(_Atomic uint64_t *c) { atomic_fetch_add_explicit(c, 1, memory_order_relaxed); }

net_def net_default_def(void)
{
    net_def d;
    memset(&d, 0, sizeof d);
    d.host = "127.0.0.1";
    d.port = 3000;
    d.exercise = 1;
    d.site = 1;
    d.app = 1;
    d.origin = net_origin_bay();
    d.entities = 1;
    d.marking = "AUVSIM";
    d.type = net_auv_type();
    d.mass = 0;
    d.receive = true;
    d.max_rate = NET_DEFAULT_RATE;
    return d;
}

int net_parse_address(const char *text, char *host, size_t host_size, int *port, char *err,
                      size_t err_size)
{
    const char *colon = text ? strrchr(text, ':') : NULL;
    if (!colon || colon == text || (size_t)(colon - text) >= host_size) {
        snprintf(err, err_size, "'%s' is not HOST:PORT", text ? text : "");
        return -1;
    }
    char *end;
    long p = strtol(colon + 1, &end, 10);
    if (end == colon + 1 || *end || p < 1 || p > 65535) {
        snprintf(err, err_size, "'%s': the port must be 1 to 65535", text);
        return -1;
    }
    memcpy(host, text, (size_t)(colon - text));
    host[colon - text] = 0;
    *port = (int)p;
    return 0;
}

/* ------------------------------------------------------------ producer side */

void net_link_publish(net_link *l, int index, double t, const dyn_state *s, bool frozen)
{
    if (!l || index < 0 || index >= l->def.entities)
        return;
    pub_state *p = &l->pub[index];
    if (p->have_prev && t < p->prev_t) /* a restarted sim (the pilot's tape): start afresh */
        memset(p, 0, sizeof *p);
    double rot[9], vel[3];
    net_rot_from_quat(s->quat, rot);
    /* Velocity over the ground: the body's velocity through the water,
     * turned into world axes, plus the world's current. */
    for (int i = 0; i < 3; i++)
        vel[i] = rot[i * 3] * s->nu[0] + rot[i * 3 + 1] * s->nu[1] + rot[i * 3 + 2] * s->nu[2] +
                 l->def.current[i];
    double acc[3] = {0, 0, 0};
    if (p->have_prev && t > p->prev_t)
        for (int i = 0; i < 3; i++)
            acc[i] = (vel[i] - p->prev_vel[i]) / (t - p->prev_t);
    p->have_prev = true;
    p->prev_t = t;
    memcpy(p->prev_vel, vel, sizeof vel);
    const unsigned joins = atomic_load_explicit(&l->joins, memory_order_relaxed);
    const bool due = !p->sent || frozen != p->was_frozen || joins != p->seen_joins ||
                     net_dr_needs_update(&p->dr, t, s->pos, rot, p->last_sent_t);
    if (!due)
        return;
    out_msg m;
    memset(&m, 0, sizeof m);
    m.kind = OUT_STATE;
    m.index = index;
    m.t = t;
    m.frozen = frozen;
    m.dr.algorithm = NET_DRM_RVW;
    m.dr.t0 = t;
    memcpy(m.dr.pos, s->pos, sizeof m.dr.pos);
    memcpy(m.dr.vel, vel, sizeof vel);
    memcpy(m.dr.acc, acc, sizeof acc);
    memcpy(m.dr.rot, rot, sizeof rot);
    for (int i = 0; i < 3; i++)
        m.dr.w[i] = s->nu[3 + i];
    if (frozen) { /* held where it is: the receivers should not move it */
        m.dr.algorithm = NET_DRM_STATIC;
        memset(m.dr.vel, 0, sizeof m.dr.vel);
        memset(m.dr.acc, 0, sizeof m.dr.acc);
        memset(m.dr.w, 0, sizeof m.dr.w);
    }
    const uint32_t tail = atomic_load_explicit(&l->tail, memory_order_relaxed);
    const uint32_t head = atomic_load_explicit(&l->head, memory_order_acquire);
    if (tail - head >= OUT_RING) {
        /* The I/O thread is behind: the PDU is lost, and the state is left
         * "unsent" so that the next step tries again. */
        bump(&l->st_queue_full);
        return;
    }
    l->ring[tail & (OUT_RING - 1)] = m;
    atomic_store_explicit(&l->tail, tail + 1, memory_order_release);
    p->sent = true;
    p->last_sent_t = t;
    p->was_frozen = frozen;
    p->seen_joins = joins;
    p->dr = m.dr;
    /* The receivers see the float32 fields: extrapolate what they see. */
    for (int i = 0; i < 3; i++) {
        p->dr.vel[i] = (float)p->dr.vel[i];
        p->dr.acc[i] = (float)p->dr.acc[i];
        p->dr.w[i] = (float)p->dr.w[i];
    }
}

void net_link_collision(net_link *l, int index, double t, const dyn_state *s,
                        const double point[3], double speed)
{
    if (!l || index < 0 || index >= l->def.entities)
        return;
    out_msg m;
    memset(&m, 0, sizeof m);
    m.kind = OUT_COLLISION;
    m.index = index;
    m.t = t;
    double rot[9];
    net_rot_from_quat(s->quat, rot);
    for (int i = 0; i < 3; i++)
        m.dr.vel[i] = rot[i * 3] * s->nu[0] + rot[i * 3 + 1] * s->nu[1] +
                      rot[i * 3 + 2] * s->nu[2] + l->def.current[i];
    /* the contact point in body axes: R^T (point - pos) */
    for (int i = 0; i < 3; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += rot[k * 3 + i] * (point[k] - s->pos[k]);
        m.point_body[i] = d;
    }
    m.speed = speed;
    m.dr.t0 = l->event_number++; /* carries the event number */
    const uint32_t tail = atomic_load_explicit(&l->tail, memory_order_relaxed);
    const uint32_t head = atomic_load_explicit(&l->head, memory_order_acquire);
    if (tail - head >= OUT_RING) {
        bump(&l->st_queue_full);
        return;
    }
    l->ring[tail & (OUT_RING - 1)] = m;
    atomic_store_explicit(&l->tail, tail + 1, memory_order_release);
}

/* ------------------------------------------------------------ I/O thread */

static void send_bytes(net_link *l, const uint8_t *buf, size_t n)
{
    ssize_t r = sendto(l->fd, buf, n, MSG_DONTWAIT, (const struct sockaddr *)&l->dest,
                       sizeof l->dest);
    if (r != (ssize_t)n) {
        bump(&l->st_send_err);
        return;
    }
    bump(&l->st_sent);
    if (l->pcap && net_pcap_write(l->pcap, &l->local, &l->dest, buf, n) != 0)
        l->write_failed = true;
}

static net_header header_for(const net_link *l, double t)
{
    net_header h = {NET_DIS_VERSION, (uint8_t)l->def.exercise, 0, 0, net_timestamp_relative(t), 0,
                    0};
    return h;
}

static void turn(const double r[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = r[i * 3] * v[0] + r[i * 3 + 1] * v[1] + r[i * 3 + 2] * v[2];
}

static void send_state(net_link *l, const out_msg *m)
{
    net_espdu e;
    memset(&e, 0, sizeof e);
    e.h = header_for(l, m->t);
    e.id = (net_entity_id){(uint16_t)l->def.site, (uint16_t)l->def.app, (uint16_t)(m->index + 1)};
    e.force = NET_FORCE_FRIENDLY;
    e.type = l->def.type;
    e.alt_type = l->def.type;
    double axes[9], v[3], ecef[3], ori[3], a[3];
    net_geo_world_axes(l->geo, axes);
    turn(axes, m->dr.vel, v);
    turn(axes, m->dr.acc, a);
    if (net_geo_world_to_ecef(l->geo, m->dr.pos, ecef) != 0) {
        bump(&l->st_send_err);
        return;
    }
    net_geo_orientation_to_dis(l->geo, m->dr.rot, ori);
    for (int i = 0; i < 3; i++) {
        e.vel[i] = (float)v[i];
        e.loc[i] = ecef[i];
        e.ori[i] = (float)ori[i];
        e.dr_acc[i] = (float)a[i];
        e.dr_angvel[i] = (float)m->dr.w[i];
    }
    e.appearance = m->frozen ? NET_APPEARANCE_FROZEN : 0;
    e.dr_algorithm = (uint8_t)m->dr.algorithm;
    e.marking_charset = 1;
    memcpy(e.marking, l->marking, sizeof e.marking);
    if (l->def.number_markings) {
        const size_t at = strlen(l->marking);
        snprintf(e.marking + at, sizeof e.marking - at, "%0*d", NET_MARKING_DIGITS,
                 m->index + 1);
    }
    uint8_t buf[NET_ESPDU_SIZE];
    size_t n = net_espdu_encode(&e, buf, sizeof buf);
    send_bytes(l, buf, n);
    l->last[m->index].valid = true;
    l->last[m->index].pdu = e;
}

static void send_collision(net_link *l, const out_msg *m)
{
    net_collision c;
    memset(&c, 0, sizeof c);
    c.h = header_for(l, m->t);
    c.issuing = (net_entity_id){(uint16_t)l->def.site, (uint16_t)l->def.app,
                                (uint16_t)(m->index + 1)};
    c.colliding = (net_entity_id){0, 0, 0}; /* the floor, a wall or the surface */
    c.event = (net_entity_id){(uint16_t)l->def.site, (uint16_t)l->def.app,
                              (uint16_t)m->dr.t0};
    c.collision_type = 0; /* inelastic */
    double axes[9], v[3];
    net_geo_world_axes(l->geo, axes);
    turn(axes, m->dr.vel, v);
    for (int i = 0; i < 3; i++) {
        c.vel[i] = (float)v[i];
        c.location[i] = (float)m->point_body[i];
    }
    c.mass = (float)l->def.mass;
    uint8_t buf[NET_COLLISION_SIZE];
    size_t n = net_collision_encode(&c, buf, sizeof buf);
    send_bytes(l, buf, n);
    bump(&l->st_col_sent);
}

/* The rate cap: a token bucket refilled at max_rate, holding at most a
 * tenth of a second's worth (at least 64), so that a burst (a newcomer
 * makes every vehicle send at once) goes out together. */
static bool may_send(net_link *l)
{
    if (!(l->def.max_rate > 0))
        return true;
    const double now = net_now(), cap = fmax(64.0, 0.1 * l->def.max_rate);
    if (l->tokens_t == 0)
        l->tokens = cap;
    else
        l->tokens = fmin(cap, l->tokens + (now - l->tokens_t) * l->def.max_rate);
    l->tokens_t = now;
    if (l->tokens < 1)
        return false;
    l->tokens -= 1;
    return true;
}

static void drain_out(net_link *l)
{
    uint32_t head = atomic_load_explicit(&l->head, memory_order_relaxed);
    const uint32_t tail = atomic_load_explicit(&l->tail, memory_order_acquire);
    while (head != tail && may_send(l)) {
        const out_msg *m = &l->ring[head & (OUT_RING - 1)];
        if (m->kind == OUT_STATE)
            send_state(l, m);
        else
            send_collision(l, m);
        head++;
        atomic_store_explicit(&l->head, head, memory_order_release);
    }
}

/* Leaving: what is still queued goes out under the cap for at most 1 s;
 * the rest (states older than the deactivations that follow them) is
 * dropped and counted, so that the exit neither bursts past the cap nor
 * waits long on it. */
static void drain_final(net_link *l)
{
    const double until = net_now() + 1.0;
    for (;;) {
        drain_out(l);
        const uint32_t head = atomic_load_explicit(&l->head, memory_order_relaxed);
        const uint32_t tail = atomic_load_explicit(&l->tail, memory_order_acquire);
        if (head == tail)
            return;
        if (net_now() >= until) {
            atomic_fetch_add_explicit(&l->st_exit_dropped, tail - head, memory_order_relaxed);
            atomic_store_explicit(&l->head, tail, memory_order_release);
            return;
        }
        struct timespec ts = {0, 5000000L};
        nanosleep(&ts, NULL);
    }
}

static int find_remote(const remote_table *t, net_entity_id id)
{
    for (int i = 0; i < t->count; i++)
        if (t->r[i].id.site == id.site && t->r[i].id.app == id.app &&
            t->r[i].id.entity == id.entity)
            return i;
    return -1;
}

static void remove_remote(remote_table *t, int i)
{
    t->r[i] = t->r[t->count - 1];
    t->count--;
}

static bool is_own(const net_link *l, net_entity_id id)
{
    return id.site == l->def.site && id.app == l->def.app && id.entity >= 1 &&
           id.entity <= l->def.entities;
}

/* Returns false for the link's own PDUs (looped back). */
static bool take_espdu(net_link *l, const net_espdu *e, double now)
{
    if (is_own(l, e->id)) {
        bump(&l->st_own);
        return false;
    }
    int i = find_remote(&l->table, e->id);
    if (e->appearance & NET_APPEARANCE_DEACTIVATED) {
        if (i >= 0) {
            remove_remote(&l->table, i);
            bump(&l->st_deactivated);
        }
        return true;
    }
    net_remote r;
    memset(&r, 0, sizeof r);
    double ecef[3] = {e->loc[0], e->loc[1], e->loc[2]}, world[3];
    if (net_geo_ecef_to_world(l->geo, ecef, world) != 0) {
        bump(&l->st_bad[NET_BAD_VALUE]);
        bump(&l->st_bad_total);
        return true;
    }
    double axes[9];
    net_geo_world_axes(l->geo, axes);
    const double v[3] = {e->vel[0], e->vel[1], e->vel[2]},
                 a[3] = {e->dr_acc[0], e->dr_acc[1], e->dr_acc[2]};
    for (int k = 0; k < 3; k++) { /* ECEF -> world: R^T */
        r.dr.vel[k] = axes[k] * v[0] + axes[3 + k] * v[1] + axes[6 + k] * v[2];
        r.dr.acc[k] = axes[k] * a[0] + axes[3 + k] * a[1] + axes[6 + k] * a[2];
        r.dr.w[k] = e->dr_angvel[k];
        r.dr.pos[k] = world[k];
    }
    const double ori[3] = {e->ori[0], e->ori[1], e->ori[2]};
    net_geo_orientation_from_dis(l->geo, ori, r.dr.rot);
    r.dr.algorithm = e->dr_algorithm >= 1 && e->dr_algorithm <= 9 ? e->dr_algorithm : NET_DRM_FPW;
    r.dr.t0 = now;
    r.id = e->id;
    r.type = e->type;
    memcpy(r.marking, e->marking, sizeof r.marking);
    r.version = e->h.version;
    r.sender_t = net_timestamp_seconds(e->h.timestamp);
    r.heard = now;
    r.frozen = (e->appearance & NET_APPEARANCE_FROZEN) != 0;
    if (i >= 0) {
        r.updates = l->table.r[i].updates + 1;
        l->table.r[i] = r;
    } else if (l->table.count < NET_MAX_REMOTES) {
        r.updates = 1;
        l->table.r[l->table.count++] = r;
        atomic_fetch_add_explicit(&l->joins, 1, memory_order_relaxed);
    } else {
        bump(&l->st_full);
    }
    return true;
}

/* One datagram: every PDU in it, or the first fault and nothing after it.
 * It goes into the log unless it was only the link's own PDUs coming back
 * (those are logged once, as sent). */
static void take_datagram(net_link *l, const uint8_t *buf, size_t n, const struct sockaddr_in *from,
                          double now)
{
    size_t at = 0;
    bool foreign = false;
    while (at < n) {
        net_pdu p;
        size_t used = 0;
        net_bad b = net_pdu_decode(buf + at, n - at, &p, &used);
        if (b != NET_OK && b != NET_IGNORED) {
            bump(&l->st_bad[b]);
            bump(&l->st_bad_total);
            return;
        }
        at += used;
        bump(&l->st_received);
        if (b == NET_IGNORED || p.h.exercise != l->def.exercise) {
            bump(&l->st_ignored);
            foreign = true;
            continue;
        }
        if (p.type == NET_PDU_ENTITY_STATE) {
            foreign = take_espdu(l, &p.u.es, now) || foreign;
        } else if (p.type == NET_PDU_COLLISION) {
            if (is_own(l, p.u.col.issuing)) {
                bump(&l->st_own);
            } else {
                bump(&l->st_col_recv);
                foreign = true;
            }
        } else {
            bump(&l->st_ignored);
            foreign = true;
        }
    }
    if (foreign && l->pcap && net_pcap_write(l->pcap, from, &l->local, buf, n) != 0)
        l->write_failed = true;
}

static void drain_in(net_link *l)
{
    uint8_t buf[NET_MAX_DATAGRAM];
    /* A bounded number per pass, so that a flood cannot starve sending. */
    for (int k = 0; k < 512; k++) {
        struct sockaddr_in from;
        socklen_t fl = sizeof from;
        ssize_t r = recvfrom(l->fd, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC,
                             (struct sockaddr *)&from, &fl);
        if (r < 0)
            return;
        if ((size_t)r > sizeof buf) { /* larger than any PDU auvsim reads */
            bump(&l->st_bad[NET_BAD_LENGTH]);
            bump(&l->st_bad_total);
            continue;
        }
        take_datagram(l, buf, (size_t)r, &from, net_now());
    }
}

static void expire(net_link *l, double now)
{
    for (int i = l->table.count - 1; i >= 0; i--)
        if (now - l->table.r[i].heard > NET_TIMEOUT_S) {
            remove_remote(&l->table, i);
            bump(&l->st_timed_out);
        }
}

static void publish_table(net_link *l)
{
    l->tb[l->back] = l->table;
    unsigned old = atomic_exchange_explicit(&l->middle, l->back | TB_FRESH, memory_order_acq_rel);
    l->back = old & ~TB_FRESH;
}

static void write_remotes(net_link *l, double now)
{
    if (!l->remotes_csv || now < l->next_csv)
        return;
    l->next_csv = now + 0.1;
    for (int i = 0; i < l->table.count; i++) {
        const net_remote *r = &l->table.r[i];
        double p[3], rot[9], phi, theta, psi;
        net_dr_at(&r->dr, now, p, rot);
        net_rot_to_euler(rot, &phi, &theta, &psi);
        fprintf(l->remotes_csv, "%.6f,%u,%u,%u,%u,%u,%u,%u,%s,%.6f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%llu\n",
                now, r->id.site, r->id.app, r->id.entity, r->type.kind, r->type.domain,
                r->type.country, r->type.category, r->marking, r->sender_t + (now - r->heard),
                p[0], p[1], p[2], phi, theta, psi, (unsigned long long)r->updates);
    }
}

static void *io_main(void *arg)
{
    net_link *l = arg;
    while (!atomic_load_explicit(&l->quit, memory_order_acquire)) {
        struct pollfd pfd = {l->fd, POLLIN, 0};
        poll(&pfd, 1, 5);
        const double now = net_now();
        if (l->def.receive)
            drain_in(l);
        drain_out(l);
        expire(l, now);
        publish_table(l);
        write_remotes(l, now);
    }
    drain_final(l);
    return NULL;
}

/* ------------------------------------------------------------ lifecycle */

static int resolve(const char *host, struct in_addr *out, char *err, size_t err_size)
{
    if (inet_pton(AF_INET, host, out) == 1)
        return 0;
    struct addrinfo hints, *res = NULL;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    int rc = getaddrinfo(host, NULL, &hints, &res);
    if (rc != 0 || !res) {
        snprintf(err, err_size, "--dis: cannot resolve '%s': %s", host, gai_strerror(rc));
        return -1;
    }
    *out = ((struct sockaddr_in *)res->ai_addr)->sin_addr;
    freeaddrinfo(res);
    return 0;
}

static int open_socket(net_link *l, char *err, size_t err_size)
{
    struct in_addr dst;
    if (resolve(l->host, &dst, err, err_size) != 0)
        return -1;
    l->fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (l->fd < 0) {
        snprintf(err, err_size, "--dis: socket: %s", strerror(errno));
        return -1;
    }
    const int one = 1;
    setsockopt(l->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const uint32_t a = ntohl(dst.s_addr);
    const bool multicast = (a >> 28) == 14;
    const bool loopback = (a >> 24) == 127;
    const bool broadcast = a == 0xffffffffu || (a & 0xff) == 0xff;
    if (broadcast && !multicast)
        setsockopt(l->fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
    memset(&l->local, 0, sizeof l->local);
    l->local.sin_family = AF_INET;
    l->local.sin_port = htons((uint16_t)(l->def.listen_port ? l->def.listen_port : l->def.port));
    /* Listen where the exercise is: the group itself, the loopback, or
     * every interface for a unicast or broadcast exercise elsewhere. */
    l->local.sin_addr.s_addr =
        multicast ? dst.s_addr : loopback ? htonl(INADDR_LOOPBACK) : htonl(INADDR_ANY);
    if (bind(l->fd, (struct sockaddr *)&l->local, sizeof l->local) != 0) {
        snprintf(err, err_size, "--dis: cannot listen on port %d: %s",
                 ntohs(l->local.sin_port), strerror(errno));
        return -1;
    }
    if (multicast) {
        struct in_addr ifa;
        const char *iface = l->def.iface ? l->def.iface : "127.0.0.1";
        if (inet_pton(AF_INET, iface, &ifa) != 1) {
            snprintf(err, err_size, "--dis-interface: '%s' is not an IPv4 address", iface);
            return -1;
        }
        struct ip_mreq mr = {dst, ifa};
        const unsigned char loop = 1, ttl = 1;
        if (setsockopt(l->fd, IPPROTO_IP, IP_MULTICAST_IF, &ifa, sizeof ifa) != 0 ||
            setsockopt(l->fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0 ||
            setsockopt(l->fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0 ||
            setsockopt(l->fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr) != 0) {
            snprintf(err, err_size, "--dis: cannot join the group %s on %s: %s", l->host, iface,
                     strerror(errno));
            return -1;
        }
        l->local.sin_addr = ifa;
    }
    memset(&l->dest, 0, sizeof l->dest);
    l->dest.sin_family = AF_INET;
    l->dest.sin_port = htons((uint16_t)l->def.port);
    l->dest.sin_addr = dst;
    return 0;
}

static void link_free(net_link *l)
{
    if (l->fd >= 0)
        close(l->fd);
    net_geo_destroy(l->geo);
    free(l->ring);
    free(l->pub);
    free(l->last);
    free(l->tb);
    free(l);
}

net_link *net_link_create(const net_def *def, char *err, size_t err_size)
{
    if (def->entities < 1 || def->entities > NET_MAX_LOCAL) {
        snprintf(err, err_size, "--dis: %d vehicles: DIS publishes 1 to %d", def->entities,
                 NET_MAX_LOCAL);
        return NULL;
    }
    if (def->exercise < 1 || def->exercise > 255 || def->site < 1 || def->site > 65534 ||
        def->app < 1 || def->app > 65534) {
        snprintf(err, err_size,
                 "--dis: exercise %d, site %d, application %d: the exercise is 1 to 255, site "
                 "and application 1 to 65534",
                 def->exercise, def->site, def->app);
        return NULL;
    }
    net_link *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    l->fd = -1;
    l->def = *def;
    snprintf(l->host, sizeof l->host, "%s", def->host ? def->host : "127.0.0.1");
    l->def.host = l->host;
    const char *mk = def->marking ? def->marking : "AUVSIM";
    const int room = 11 - (def->number_markings ? NET_MARKING_DIGITS : 0);
    for (int i = 0; i < room && mk[i]; i++)
        l->marking[i] = (char)(mk[i] >= 32 && mk[i] < 127 ? mk[i] : '?');
    l->def.marking = l->marking;
    l->ring = calloc(OUT_RING, sizeof *l->ring);
    l->pub = calloc((size_t)def->entities, sizeof *l->pub);
    l->last = calloc((size_t)def->entities, sizeof *l->last);
    l->tb = calloc(3, sizeof *l->tb);
    if (!l->ring || !l->pub || !l->last || !l->tb) {
        snprintf(err, err_size, "out of memory");
        link_free(l);
        return NULL;
    }
    l->back = 0;
    atomic_init(&l->middle, 1u);
    l->front = 2;
    l->geo = net_geo_create(&def->origin, err, err_size);
    if (!l->geo || open_socket(l, err, err_size) != 0) {
        link_free(l);
        return NULL;
    }
    l->def.log_path = NULL;
    l->def.remotes_path = NULL;
    if (def->log_path) {
        snprintf(l->log_path, sizeof l->log_path, "%s", def->log_path);
        l->pcap = net_pcap_writer_open(l->log_path, err, err_size);
        if (!l->pcap) {
            link_free(l);
            return NULL;
        }
    }
    if (def->remotes_path) {
        snprintf(l->remotes_path, sizeof l->remotes_path, "%s", def->remotes_path);
        snprintf(l->remotes_tmp, sizeof l->remotes_tmp, "%s.tmp.%ld", def->remotes_path,
                 (long)getpid());
        l->remotes_csv = fopen(l->remotes_tmp, "w");
        if (!l->remotes_csv) {
            snprintf(err, err_size, "%s: cannot write: %s", def->remotes_path, strerror(errno));
            net_pcap_writer_close(l->pcap, 0, NULL, 0);
            link_free(l);
            return NULL;
        }
        fputs("wall_t,site,app,entity,kind,domain,country,category,marking,sender_t,x,y,z,phi,"
              "theta,psi,updates\n",
              l->remotes_csv);
    }
    if (pthread_create(&l->thread, NULL, io_main, l) != 0) {
        snprintf(err, err_size, "cannot start the DIS thread");
        if (l->remotes_csv) {
            fclose(l->remotes_csv);
            remove(l->remotes_tmp);
        }
        net_pcap_writer_close(l->pcap, 0, NULL, 0);
        link_free(l);
        return NULL;
    }
    l->started = true;
    return l;
}

void net_link_stop(net_link *l)
{
    if (!l || l->stopped)
        return;
    l->stopped = true;
    atomic_store_explicit(&l->quit, 1, memory_order_release);
    pthread_join(l->thread, NULL);
    /* Leaving the exercise: each entity's last state once more, marked
     * deactivated (IEEE 1278.1-2012 5.3.2: the final ESPDU of an entity
     * that is removed), so receivers drop it now rather than after 12 s. */
    for (int i = 0; i < l->def.entities; i++) {
        if (!l->last[i].valid)
            continue;
        net_espdu e = l->last[i].pdu;
        e.appearance |= NET_APPEARANCE_DEACTIVATED;
        uint8_t buf[NET_ESPDU_SIZE];
        size_t n = net_espdu_encode(&e, buf, sizeof buf);
        send_bytes(l, buf, n);
    }
}

int net_link_destroy(net_link *l, char *err, size_t err_size)
{
    if (!l)
        return 0;
    net_link_stop(l);
    int rc = 0;
    if (l->remotes_csv) {
        bool bad = fflush(l->remotes_csv) != 0 || ferror(l->remotes_csv);
        bad = fclose(l->remotes_csv) != 0 || bad;
        if (bad || rename(l->remotes_tmp, l->remotes_path) != 0) {
            snprintf(err, err_size, "%s: write failed", l->remotes_path);
            remove(l->remotes_tmp);
            rc = -1;
        }
    }
    if (l->pcap && net_pcap_writer_close(l->pcap, !l->write_failed, rc ? NULL : err, err_size) != 0)
        rc = -1;
    else if (l->write_failed && rc == 0) {
        snprintf(err, err_size, "%s: write failed", l->log_path);
        rc = -1;
    }
    link_free(l);
    return rc;
}

int net_link_remotes(net_link *l, net_remote *out, int max)
{
    if (!l)
        return 0;
    unsigned m = atomic_load_explicit(&l->middle, memory_order_acquire);
    if (m & TB_FRESH) {
        unsigned old = atomic_exchange_explicit(&l->middle, l->front, memory_order_acq_rel);
        l->front = old & ~TB_FRESH;
        l->reader_has = true;
    }
    if (!l->reader_has)
        return 0;
    const remote_table *t = &l->tb[l->front];
    int n = t->count < max ? t->count : max;
    memcpy(out, t->r, (size_t)n * sizeof *out);
    return n;
}

net_geoid_state net_link_geoid(const net_link *l, double *n, char *why, size_t why_size)
{
    return net_geo_geoid(l->geo, n, why, why_size);
}

int net_link_geoid_warning(const net_link *l, char *buf, size_t size)
{
    char why[200];
    if (size)
        buf[0] = 0;
    if (net_link_geoid(l, NULL, why, sizeof why) != NET_GEOID_MISSING)
        return 0;
    snprintf(buf, size,
             "warning: no geoid (%s): heights are taken above the WGS84 ellipsoid instead of "
             "mean sea level, so every entity is off by the geoid undulation (-34 m in Monterey "
             "Bay); install Debian's proj-data",
             why);
    return 1;
}

net_stats net_link_stats(const net_link *l)
{
    net_stats s;
    memset(&s, 0, sizeof s);
    if (!l)
        return s;
    net_link *m = (net_link *)l; /* atomics are read only */
    s.sent = atomic_load(&m->st_sent);
    s.received = atomic_load(&m->st_received);
    s.own = atomic_load(&m->st_own);
    s.ignored = atomic_load(&m->st_ignored);
    s.remotes_dropped_full = atomic_load(&m->st_full);
    s.send_errors = atomic_load(&m->st_send_err);
    s.queue_full = atomic_load(&m->st_queue_full);
    s.collisions_sent = atomic_load(&m->st_col_sent);
    s.collisions_received = atomic_load(&m->st_col_recv);
    s.timed_out = atomic_load(&m->st_timed_out);
    s.deactivated = atomic_load(&m->st_deactivated);
    s.bad_total = atomic_load(&m->st_bad_total);
    s.dropped_at_exit = atomic_load(&m->st_exit_dropped);
    for (int i = 0; i < NET_BAD_COUNT; i++)
        s.bad[i] = atomic_load(&m->st_bad[i]);
    return s;
}

void net_stats_format(const net_stats *s, char *buf, size_t size)
{
    snprintf(buf, size,
             "sent %llu (collisions %llu), received %llu (own %llu, ignored %llu), bad %llu "
             "(short %llu, truncated %llu, wrong length %llu, wrong version %llu, bad value "
             "%llu), timed out %llu, deactivated %llu, send errors %llu, queue full %llu, "
             "dropped at exit %llu",
             (unsigned long long)s->sent, (unsigned long long)s->collisions_sent,
             (unsigned long long)s->received, (unsigned long long)s->own,
             (unsigned long long)s->ignored, (unsigned long long)s->bad_total,
             (unsigned long long)s->bad[NET_BAD_SHORT], (unsigned long long)s->bad[NET_BAD_TRUNCATED],
             (unsigned long long)s->bad[NET_BAD_LENGTH], (unsigned long long)s->bad[NET_BAD_VERSION],
             (unsigned long long)s->bad[NET_BAD_VALUE], (unsigned long long)s->timed_out,
             (unsigned long long)s->deactivated, (unsigned long long)s->send_errors,
             (unsigned long long)s->queue_full, (unsigned long long)s->dropped_at_exit);
}
