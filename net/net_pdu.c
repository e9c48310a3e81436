/* SPDX-License-Identifier: MIT
 * The PDU codec: IEEE 1278.1-2012 Entity State (7.2.2), Collision (7.2.3)
 * and Remove Entity (7.5.3) PDUs, big-endian, field by field. Decoding
 * never trusts the datagram: every read is bounds-checked against the
 * datagram's length, the header's length must fit both the datagram and the
 * PDU type, and the numbers the simulation would use must be finite. */
#include "net.h"

#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------- writer */

typedef struct wbuf {
    uint8_t *p;
    size_t n, cap;
} wbuf;

static void put8(wbuf *b, uint8_t v)
{
    if (b->n < b->cap)
        b->p[b->n] = v;
    b->n++;
}
static void put16(wbuf *b, uint16_t v)
{
    put8(b, (uint8_t)(v >> 8));
    put8(b, (uint8_t)v);
}
static void put32(wbuf *b, uint32_t v)
{
    put16(b, (uint16_t)(v >> 16));
    put16(b, (uint16_t)v);
}
static void put64(wbuf *b, uint64_t v)
{
    put32(b, (uint32_t)(v >> 32));
    put32(b, (uint32_t)v);
}
static void putf(wbuf *b, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put32(b, u);
}
static void putd(wbuf *b, double d)
{
    uint64_t u;
    memcpy(&u, &d, 8);
    put64(b, u);
}
static void put_id(wbuf *b, const net_entity_id *id)
{
    put16(b, id->site);
    put16(b, id->app);
    put16(b, id->entity);
}
static void put_type(wbuf *b, const net_entity_type *t)
{
    put8(b, t->kind);
    put8(b, t->domain);
    put16(b, t->country);
    put8(b, t->category);
    put8(b, t->subcategory);
    put8(b, t->specific);
    put8(b, t->extra);
}
static void put_header(wbuf *b, const net_header *h, uint8_t type, uint8_t family, uint16_t len)
{
    put8(b, h->version);
    put8(b, h->exercise);
    put8(b, type);
    put8(b, family);
    put32(b, h->timestamp);
    put16(b, len);
    put8(b, h->status);
    put8(b, 0);
}

size_t net_espdu_encode(const net_espdu *p, uint8_t *buf, size_t cap)
{
    if (cap < NET_ESPDU_SIZE)
        return 0;
    wbuf b = {buf, 0, cap};
    put_header(&b, &p->h, NET_PDU_ENTITY_STATE, NET_FAMILY_ENTITY_INFO, NET_ESPDU_SIZE);
    put_id(&b, &p->id);
    put8(&b, p->force);
    put8(&b, 0); /* no variable parameter records */
    put_type(&b, &p->type);
    put_type(&b, &p->alt_type);
    for (int i = 0; i < 3; i++)
        putf(&b, p->vel[i]);
    for (int i = 0; i < 3; i++)
        putd(&b, p->loc[i]);
    for (int i = 0; i < 3; i++)
        putf(&b, p->ori[i]);
    put32(&b, p->appearance);
    put8(&b, p->dr_algorithm);
    for (int i = 0; i < 15; i++)
        put8(&b, p->dr_other[i]);
    for (int i = 0; i < 3; i++)
        putf(&b, p->dr_acc[i]);
    for (int i = 0; i < 3; i++)
        putf(&b, p->dr_angvel[i]);
    put8(&b, p->marking_charset);
    for (int i = 0; i < 11; i++)
        put8(&b, (uint8_t)p->marking[i]);
    put32(&b, p->capabilities);
    return b.n;
}

size_t net_collision_encode(const net_collision *p, uint8_t *buf, size_t cap)
{
    if (cap < NET_COLLISION_SIZE)
        return 0;
    wbuf b = {buf, 0, cap};
    put_header(&b, &p->h, NET_PDU_COLLISION, NET_FAMILY_ENTITY_INFO, NET_COLLISION_SIZE);
    put_id(&b, &p->issuing);
    put_id(&b, &p->colliding);
    put_id(&b, &p->event);
    put8(&b, p->collision_type);
    put8(&b, 0);
    for (int i = 0; i < 3; i++)
        putf(&b, p->vel[i]);
    putf(&b, p->mass);
    for (int i = 0; i < 3; i++)
        putf(&b, p->location[i]);
    return b.n;
}

size_t net_remove_entity_encode(const net_remove_entity *p, uint8_t *buf, size_t cap)
{
    if (cap < NET_REMOVE_ENTITY_SIZE)
        return 0;
    wbuf b = {buf, 0, cap};
    put_header(&b, &p->h, NET_PDU_REMOVE_ENTITY, NET_FAMILY_SIMULATION_MANAGEMENT,
               NET_REMOVE_ENTITY_SIZE);
    put_id(&b, &p->originating);
    put_id(&b, &p->receiving);
    put32(&b, p->request_id);
    return b.n;
}

/* ---------------------------------------------------------------- reader */

/* Reads within [p, end) only; callers check the length first, so the
 * bounds test here is the second line of defence. */
typedef struct rbuf {
    const uint8_t *p;
    size_t n, at;
} rbuf;

static uint8_t get8(rbuf *b) { return b->at < b->n ? b->p[b->at++] : (b->at++, 0); }
static uint16_t get16(rbuf *b)
{
    uint16_t hi = get8(b);
    return (uint16_t)(hi << 8 | get8(b));
}
static uint32_t get32(rbuf *b)
{
    uint32_t hi = get16(b);
    return hi << 16 | get16(b);
}
static uint64_t get64(rbuf *b)
{
    uint64_t hi = get32(b);
    return hi << 32 | get32(b);
}
static float getf(rbuf *b)
{
    uint32_t u = get32(b);
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static double getd(rbuf *b)
{
    uint64_t u = get64(b);
    double d;
    memcpy(&d, &u, 8);
    return d;
}
static void get_id(rbuf *b, net_entity_id *id)
{
    id->site = get16(b);
    id->app = get16(b);
    id->entity = get16(b);
}
static void get_type(rbuf *b, net_entity_type *t)
{
    t->kind = get8(b);
    t->domain = get8(b);
    t->country = get16(b);
    t->category = get8(b);
    t->subcategory = get8(b);
    t->specific = get8(b);
    t->extra = get8(b);
}

static net_bad decode_espdu(rbuf *b, net_espdu *e)
{
    get_id(b, &e->id);
    e->force = get8(b);
    e->var_params = get8(b);
    if (b->n != (size_t)NET_ESPDU_SIZE + (size_t)e->var_params * NET_VARPARAM_SIZE)
        return NET_BAD_LENGTH;
    get_type(b, &e->type);
    get_type(b, &e->alt_type);
    for (int i = 0; i < 3; i++)
        e->vel[i] = getf(b);
    for (int i = 0; i < 3; i++)
        e->loc[i] = getd(b);
    for (int i = 0; i < 3; i++)
        e->ori[i] = getf(b);
    e->appearance = get32(b);
    e->dr_algorithm = get8(b);
    for (int i = 0; i < 15; i++)
        e->dr_other[i] = get8(b);
    for (int i = 0; i < 3; i++)
        e->dr_acc[i] = getf(b);
    for (int i = 0; i < 3; i++)
        e->dr_angvel[i] = getf(b);
    e->marking_charset = get8(b);
    for (int i = 0; i < 11; i++) {
        uint8_t c = get8(b);
        e->marking[i] = (char)(c >= 32 && c < 127 ? c : (c ? '?' : 0));
    }
    e->marking[11] = 0;
    e->capabilities = get32(b);
    for (int i = 0; i < 3; i++)
        if (!isfinite(e->loc[i]) || !isfinite(e->vel[i]) || !isfinite(e->ori[i]) ||
            !isfinite(e->dr_acc[i]) || !isfinite(e->dr_angvel[i]))
            return NET_BAD_VALUE;
    /* A location inside the Earth's core or beyond geostationary orbit is
     * not an entity position any simulator means. */
    const double r = sqrt(e->loc[0] * e->loc[0] + e->loc[1] * e->loc[1] + e->loc[2] * e->loc[2]);
    if (r > 1e8)
        return NET_BAD_VALUE;
    /* Nor is a speed over 100 km/s or an acceleration over 100 km/s^2:
     * dead-reckoned for the 12 s time-out they would carry the entity past
     * what a float (the renderer's) holds. */
    const double v = sqrt((double)e->vel[0] * e->vel[0] + (double)e->vel[1] * e->vel[1] +
                          (double)e->vel[2] * e->vel[2]);
    const double a = sqrt((double)e->dr_acc[0] * e->dr_acc[0] +
                          (double)e->dr_acc[1] * e->dr_acc[1] +
                          (double)e->dr_acc[2] * e->dr_acc[2]);
    if (v > 1e5 || a > 1e5)
        return NET_BAD_VALUE;
    return NET_OK;
}

static net_bad decode_collision(rbuf *b, net_collision *c)
{
    if (b->n != NET_COLLISION_SIZE)
        return NET_BAD_LENGTH;
    get_id(b, &c->issuing);
    get_id(b, &c->colliding);
    get_id(b, &c->event);
    c->collision_type = get8(b);
    (void)get8(b);
    for (int i = 0; i < 3; i++)
        c->vel[i] = getf(b);
    c->mass = getf(b);
    for (int i = 0; i < 3; i++)
        c->location[i] = getf(b);
    for (int i = 0; i < 3; i++)
        if (!isfinite(c->vel[i]) || !isfinite(c->location[i]))
            return NET_BAD_VALUE;
    return isfinite(c->mass) ? NET_OK : NET_BAD_VALUE;
}

static net_bad decode_remove(rbuf *b, net_remove_entity *r)
{
    if (b->n != NET_REMOVE_ENTITY_SIZE)
        return NET_BAD_LENGTH;
    get_id(b, &r->originating);
    get_id(b, &r->receiving);
    r->request_id = get32(b);
    return NET_OK;
}

net_bad net_pdu_decode(const uint8_t *buf, size_t n, net_pdu *out, size_t *used)
{
    memset(out, 0, sizeof *out);
    *used = 0;
    if (n < NET_HEADER_SIZE)
        return NET_BAD_SHORT;
    rbuf hb = {buf, NET_HEADER_SIZE, 0};
    net_header h;
    h.version = get8(&hb);
    h.exercise = get8(&hb);
    h.type = get8(&hb);
    h.family = get8(&hb);
    h.timestamp = get32(&hb);
    h.length = get16(&hb);
    h.status = get8(&hb);
    if (h.version < 5 || h.version > 7)
        return NET_BAD_VERSION;
    if (h.length < NET_HEADER_SIZE)
        return NET_BAD_LENGTH;
    if (h.length > n)
        return NET_BAD_TRUNCATED;
    *used = h.length;
    out->h = h;
    out->type = h.type;
    rbuf b = {buf, h.length, NET_HEADER_SIZE};
    switch (h.type) {
    case NET_PDU_ENTITY_STATE:
        if (h.length < NET_ESPDU_SIZE)
            return NET_BAD_LENGTH;
        out->u.es.h = h;
        return decode_espdu(&b, &out->u.es);
    case NET_PDU_COLLISION:
        out->u.col.h = h;
        return decode_collision(&b, &out->u.col);
    case NET_PDU_REMOVE_ENTITY:
        out->u.rm.h = h;
        return decode_remove(&b, &out->u.rm);
    default:
        return NET_IGNORED;
    }
}

const char *net_bad_name(net_bad b)
{
    static const char *const names[NET_BAD_COUNT] = {
        "ok", "short", "truncated", "wrong length", "wrong version", "bad value", "ignored"};
    return (unsigned)b < NET_BAD_COUNT ? names[b] : "?";
}

net_entity_type net_auv_type(void)
{
    net_entity_type t = {NET_KIND_PLATFORM, NET_DOMAIN_SUBSURFACE, NET_COUNTRY_USA,
                         NET_CATEGORY_UUV, NET_SUBCATEGORY_AUV, 0, 0};
    return t;
}

/* The time stamp counts units of 3600 s / 2^31 past the hour in bits 1..31. */
uint32_t net_timestamp_relative(double t)
{
    double past = fmod(t, 3600.0);
    if (past < 0)
        past += 3600.0;
    uint64_t units = (uint64_t)llround(past * (2147483648.0 / 3600.0));
    if (units >= 2147483648ull)
        units = 0;
    return (uint32_t)(units << 1);
}

double net_timestamp_seconds(uint32_t ts) { return (double)(ts >> 1) * (3600.0 / 2147483648.0); }
