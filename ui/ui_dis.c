/* SPDX-License-Identifier: MIT
 * The DIS exercise in the piloting window (docs/dis.md): the link is opened
 * with the world's origin and the vehicle, the sim's fleet hook publishes
 * the vehicle (and its contacts as Collision PDUs) on the dynamics thread,
 * and the render thread takes the other entities each frame, dead-reckons
 * them to the moment it draws, draws them and lists them in the "dis"
 * panel. The socket is the link's I/O thread's alone: neither the dynamics
 * nor the render thread ever waits on it. */
#include "ui_internal.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define UI_DIS_LISTED 12 /* rows of the panel's entity list */

/* One per sim: the link's ring has one producer, so only the sim whose
 * token is `owner` publishes. A restart creates the new sim (its hook
 * returns at once), joins the old one, and only then hands ownership over. */
typedef struct ui_dis_token {
    struct ui_dis *u;
    unsigned prev_features; /* that sim's dynamics thread: contact onset per feature */
} ui_dis_token;

typedef struct ui_dis {
    net_link *link;
    char addr[300];
    ui_dis_token token[2];
    int next_token;
    _Atomic(ui_dis_token *) owner;
    /* render thread only */
    net_remote remotes[NET_MAX_REMOTES];
    int count;
    ren_other others[NET_MAX_REMOTES];
    net_stats stats;
    double own[3]; /* the vehicle's position when the table was taken */
} ui_dis;

int ui_dis_open(ui_app *a, char *err, size_t err_size)
{
    net_def d = a->def.dis;
    char e2[400];
    if (!a->def.dis_origin_given &&
        net_origin_for_world(a->world.name, a->world.has_grid ? &a->world.grid : NULL, &d.origin,
                             e2, sizeof e2) != 0) {
        snprintf(err, err_size, "--dis: %s", e2);
        return -1;
    }
    if (!d.marking)
        d.marking = a->veh.name[0] ? a->veh.name : "NPS AUV II";
    d.mass = a->veh.mass;
    d.entities = 1;
    ui_dis *u = calloc(1, sizeof *u);
    if (!u) {
        snprintf(err, err_size, "out of memory");
        return -1;
    }
    u->link = net_link_create(&d, err, err_size);
    if (!u->link) {
        free(u);
        return -1;
    }
    snprintf(u->addr, sizeof u->addr, "%s:%d ex %d id %d:%d:1", d.host, d.port, d.exercise,
             d.site, d.app);
    a->dis = u;
    char warn[400];
    if (net_link_geoid_warning(u->link, warn, sizeof warn))
        fprintf(stderr, "auvsim pilot: dis: %s\n", warn);
    if (a->def.verbose)
        fprintf(stderr, "auvsim pilot: dis: %s, origin %s\n", u->addr, d.origin.source);
    return 0;
}

void ui_dis_close(ui_app *a)
{
    if (!a->dis)
        return;
    char err[600] = "";
    if (net_link_destroy(a->dis->link, err, sizeof err) != 0)
        fprintf(stderr, "auvsim pilot: dis: %s\n", err);
    free(a->dis);
    a->dis = NULL;
}

/* Dynamics thread: the vehicle's state, and a Collision PDU for each new
 * contact feature in the forces of the step just taken. */
static void dis_hook(void *user, uint64_t n, double t, const dyn_state *states,
                     const dyn_forces *forces, int count, const uint8_t *frozen)
{
    (void)n;
    ui_dis_token *tk = user;
    ui_dis *u = tk->u;
    if (atomic_load_explicit(&u->owner, memory_order_acquire) != tk)
        return;
    for (int i = 0; i < count; i++)
        net_link_publish(u->link, i, t, &states[i], frozen[i] != 0);
    if (count < 1)
        return;
    const dyn_contact_set *cs = &forces[0].contacts;
    const unsigned fresh = cs->features & ~tk->prev_features;
    tk->prev_features = cs->features;
    for (int f = 0; f < DYN_FEAT_COUNT && fresh; f++) {
        if (!(fresh & (1u << f)))
            continue;
        for (int k = 0; k < cs->kept; k++)
            if (cs->c[k].feature == f) {
                net_link_collision(u->link, 0, t, &states[0], cs->c[k].point, cs->c[k].speed);
                break;
            }
    }
}

void ui_dis_sim_def(ui_app *a, eng_sim_def *d)
{
    if (!a->dis)
        return;
    ui_dis *u = a->dis;
    ui_dis_token *tk = &u->token[u->next_token];
    u->next_token ^= 1;
    tk->u = u;
    tk->prev_features = 0;
    d->fleet_hook = dis_hook;
    d->fleet_hook_user = tk;
}

void ui_dis_sim_started(ui_app *a, const eng_sim_def *d)
{
    if (a->dis)
        atomic_store_explicit(&a->dis->owner, (ui_dis_token *)d->fleet_hook_user,
                              memory_order_release);
}

/* Colours by domain: other AUVs orange, surface yellow, air red, the rest
 * violet (SISO-REF-010 platform domains). */
static ren_rgba tint_for(const net_remote *r)
{
    if (r->type.kind == NET_KIND_PLATFORM) {
        switch (r->type.domain) {
        case 4: return (ren_rgba){1.0f, 0.55f, 0.15f, 1};
        case 3: return (ren_rgba){1.0f, 0.90f, 0.20f, 1};
        case 2: return (ren_rgba){1.0f, 0.25f, 0.25f, 1};
        default: break;
        }
    }
    return (ren_rgba){0.75f, 0.45f, 1.0f, 1};
}

void ui_dis_frame(ui_app *a, ren_scene *sc)
{
    ui_dis *u = a->dis;
    if (!u)
        return;
    u->count = net_link_remotes(u->link, u->remotes, NET_MAX_REMOTES);
    u->stats = net_link_stats(u->link);
    const double now = net_now();
    for (int i = 0; i < u->count; i++) {
        net_remote *r = &u->remotes[i];
        double p[3], rot[9];
        net_dr_at(&r->dr, now, p, rot);
        /* the drawn (and listed) state is the dead-reckoned one */
        memcpy(r->dr.pos, p, sizeof p);
        memcpy(r->dr.rot, rot, sizeof rot);
        r->dr.t0 = now;
        ren_other *o = &u->others[i];
        /* column-major H: columns are the body axes in world, then the position */
        for (int c = 0; c < 3; c++) {
            for (int k = 0; k < 3; k++)
                o->H[c * 4 + k] = rot[k * 3 + c];
            o->H[c * 4 + 3] = 0;
        }
        o->H[12] = p[0];
        o->H[13] = p[1];
        o->H[14] = p[2];
        o->H[15] = 1;
        o->tint = tint_for(r);
        /* Aircraft and ships are drawn larger than an AUV, so that they
         * read as what they are from the orbit view. */
        o->scale = r->type.kind == NET_KIND_PLATFORM && r->type.domain != 4 ? 4.0 : 1.0;
    }
    memcpy(u->own, a->snap.state.pos, sizeof u->own);
    sc->others = u->others;
    sc->other_count = u->count;
}

int ui_dis_panel_content_h(const ui_app *a)
{
    const int shown = a->dis ? (a->dis->count < UI_DIS_LISTED ? a->dis->count : UI_DIS_LISTED) : 0;
    return (3 + (shown ? shown : 1)) * a->line_h + 6;
}

static const char *domain_name(const net_entity_type *t)
{
    static const char *const names[] = {"other", "land", "air", "surface", "subsurface", "space"};
    if (t->kind != NET_KIND_PLATFORM)
        return t->kind == 3 ? "life form" : t->kind == 2 ? "munition" : "entity";
    return t->domain < 6 ? names[t->domain] : "platform";
}

void ui_dis_panel_draw(ui_app *a, float x, float y, float w)
{
    ren_ctx *r = a->ren;
    const int lh = a->line_h;
    const ren_rgba fg = {0.85f, 0.92f, 1.0f, 1}, dim = {0.60f, 0.70f, 0.80f, 1};
    char buf[200];
    ui_dis *u = a->dis;
    if (!u) {
        ren_2d_text(r, x + 6, y + 2, "not in an exercise (pilot --dis HOST:PORT)", dim);
        return;
    }
    ren_2d_text(r, x + 6, y + 2, u->addr, fg);
    snprintf(buf, sizeof buf, "sent %llu  received %llu  bad %llu",
             (unsigned long long)u->stats.sent, (unsigned long long)u->stats.received,
             (unsigned long long)u->stats.bad_total);
    ren_2d_text(r, x + 6, y + 2 + lh, buf, dim);
    snprintf(buf, sizeof buf, "%d other entit%s (timed out %llu, left %llu)", u->count,
             u->count == 1 ? "y" : "ies", (unsigned long long)u->stats.timed_out,
             (unsigned long long)u->stats.deactivated);
    ren_2d_text(r, x + 6, y + 2 + 2 * lh, buf, dim);
    if (u->count == 0) {
        ren_2d_text(r, x + 6, y + 2 + 3 * lh, "none heard", dim);
        return;
    }
    for (int i = 0; i < u->count && i < UI_DIS_LISTED; i++) {
        const net_remote *e = &u->remotes[i];
        const double dn = e->dr.pos[0] - u->own[0], de = e->dr.pos[1] - u->own[1];
        double brg = atan2(de, dn) / DYN_DEG;
        if (brg < 0)
            brg += 360;
        snprintf(buf, sizeof buf, "%-11s %u:%u:%u %s %.0f m %03.0f %s %.0f m", e->marking,
                 e->id.site, e->id.app, e->id.entity, domain_name(&e->type), hypot(dn, de), brg,
                 e->dr.pos[2] >= 0 ? "depth" : "alt", fabs(e->dr.pos[2]));
        ren_2d_text(r, x + 6, y + 2 + (3 + i) * lh, buf, tint_for(e));
    }
    (void)w;
}

net_link *ui_dis_link(ui_app *a) { return a->dis ? a->dis->link : NULL; }
int ui_dis_remote_count(const ui_app *a) { return a->dis ? a->dis->count : 0; }
