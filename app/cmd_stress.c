/* SPDX-License-Identifier: MIT
 * auvsim stress: N vehicles through the engine's fleet with seeded random
 * command programs made to break the constraints (full rudder and planes,
 * rpm reversals, dives into the floor, climbs through the surface, head-on
 * wall runs, grazing contacts, coasting), counting violations
 * (docs/constraints.md, "The stress test"). Same seed, same table (all but
 * the timing columns). A campaign splits into shards (--shard K/N, --out
 * F.json) that `auvsim stress merge` puts back together (docs/campaigns.md):
 * every vehicle depends only on the seed and its own index, never on the
 * others, so that a shard's vehicles fly exactly as in the whole fleet. */
#include "cli_util.h"
#include "stress_dis.h"
#include "stress_missions.h"
#include "stress.h"
#include "wld.h"

#include "dyn.h"
#include "eng.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Tolerances of the checks: TOL_WALL, TOL_FLOOR and TOL_FLOOR_SILT are in
 * stress.h (the table prints them). */
#define TOL_SURFACE 0.05   /* m above the freeboard */
#define ENERGY_REL 0.05    /* energy may not grow by more than 5 % of the kinetic */
#define ENERGY_ABS 50.0    /* ... plus 50 J, while coasting */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void pace_until(double wall)
{
    const double wait = wall - now_s();
    if (wait <= 0)
        return;
    struct timespec ts = {(time_t)wait, (long)((wait - (double)(time_t)wait) * 1e9)};
    nanosleep(&ts, NULL);
}


enum {
    PROG_FULL_TURN,   /* full rudder and planes at full rpm */
    PROG_RPM_REVERSE, /* rpm reversals */
    PROG_DIVE,        /* nose down into the floor */
    PROG_CLIMB,       /* nose up through the surface */
    PROG_STRAIGHT,    /* head-on runs at whatever is ahead (walls) */
    PROG_GRAZE,       /* small fins: long grazing contacts */
    PROG_COAST,       /* everything off: the energy check */
    PROG_WILD,        /* anything, beyond the limits too (clipping) */
    PROG_COUNT
};

typedef struct veh_prog {
    uint64_t rng;
    double seg_end;
    int kind;
    unsigned prev_features;
    int energy_on;
    double energy0, ke0, coast_from;
} veh_prog;

static void new_segment(veh_prog *p, const dyn_vehicle *v, double t, dyn_command *c)
{
    p->kind = (int)(stress_rng_next(&p->rng) % PROG_COUNT);
    p->seg_end = t + stress_rng_uniform(&p->rng, 2, 20);
    const double fin = 20 * DYN_DEG, rpm = v->act_max[DYN_ACT_RPM];
    const double sgn = (stress_rng_next(&p->rng) & 1) ? 1 : -1;
    memset(c, 0, sizeof *c);
    switch (p->kind) {
    case PROG_FULL_TURN:
        c->act[DYN_ACT_RUDDER] = sgn * fin;
        c->act[DYN_ACT_STERN] = stress_rng_uniform(&p->rng, -fin, fin);
        c->act[DYN_ACT_BOW_PORT] = c->act[DYN_ACT_BOW_STBD] = stress_rng_uniform(&p->rng, -fin, fin);
        c->act[DYN_ACT_RPM] = rpm;
        break;
    case PROG_RPM_REVERSE:
        c->act[DYN_ACT_RPM] = -sgn * rpm;
        c->act[DYN_ACT_RUDDER] = stress_rng_uniform(&p->rng, -fin, fin);
        p->seg_end = t + stress_rng_uniform(&p->rng, 1, 6);
        break;
    case PROG_DIVE:
        c->act[DYN_ACT_STERN] = fin;
        c->act[DYN_ACT_BOW_PORT] = c->act[DYN_ACT_BOW_STBD] = -fin;
        c->act[DYN_ACT_RPM] = rpm;
        break;
    case PROG_CLIMB:
        c->act[DYN_ACT_STERN] = -fin;
        c->act[DYN_ACT_BOW_PORT] = c->act[DYN_ACT_BOW_STBD] = fin;
        c->act[DYN_ACT_RPM] = rpm;
        break;
    case PROG_STRAIGHT:
        c->act[DYN_ACT_RPM] = rpm;
        break;
    case PROG_GRAZE:
        c->act[DYN_ACT_RUDDER] = stress_rng_uniform(&p->rng, -5, 5) * DYN_DEG;
        c->act[DYN_ACT_STERN] = stress_rng_uniform(&p->rng, -5, 5) * DYN_DEG;
        c->act[DYN_ACT_RPM] = stress_rng_uniform(&p->rng, 0.5, 1) * rpm;
        break;
    case PROG_COAST:
        break;
    default: /* PROG_WILD */
        for (int a = 0; a < DYN_ACT_RPM; a++)
            c->act[a] = stress_rng_uniform(&p->rng, -30, 30) * DYN_DEG;
        c->act[DYN_ACT_BOW_STBD] = c->act[DYN_ACT_BOW_PORT];
        c->act[DYN_ACT_RPM] = stress_rng_uniform(&p->rng, -2000, 2000);
        break;
    }
    p->energy_on = 0;
    p->coast_from = t + 1.5; /* actuators settle (T = 0.1 s) before the window opens */
}

/* A start inside the world: pool anywhere the hull fits whatever its
 * heading, sea near the surface,
 * floors over water 5 to 300 m deep, half near the floor and half near the
 * surface. */
static void initial_state(const wld_world *w, const dyn_vehicle *v, uint64_t *rng,
                          dyn_state *s)
{
    *s = dyn_state_zero();
    dyn_state_set_euler(s, 0, stress_rng_uniform(rng, -0.2, 0.2), stress_rng_uniform(rng, -DYN_PI, DYN_PI));
    s->nu[0] = stress_rng_uniform(rng, 0, 1.9);
    s->act[DYN_ACT_RPM] = s->nu[0] * 795.7747;
    if (s->act[DYN_ACT_RPM] > v->act_max[DYN_ACT_RPM])
        s->act[DYN_ACT_RPM] = v->act_max[DYN_ACT_RPM];
    const double half = v->p[DYN_P_L] / 2 + 0.5;
    switch (w->kind) {
    case WLD_POOL:
        s->pos[0] = stress_rng_uniform(rng, -DYN_POOL_LENGTH_M / 2 + half, DYN_POOL_LENGTH_M / 2 - half);
        s->pos[1] = stress_rng_uniform(rng, -DYN_POOL_WIDTH_M / 2 + half, DYN_POOL_WIDTH_M / 2 - half);
        s->pos[2] = stress_rng_uniform(rng, 0.5, DYN_POOL_DEPTH_M - 0.5);
        dyn_state_set_euler(s, 0, 0, stress_rng_uniform(rng, -DYN_PI, DYN_PI));
        break;
    case WLD_FLOOR: {
        const ter_grid *g = &w->grid;
        const double ex = (g->rows - 1) * g->dy * 0.45, ey = (g->cols - 1) * g->dx * 0.45;
        double depth = 50, n[3];
        int mat;
        for (int tries = 0; tries < 200; tries++) {
            s->pos[0] = stress_rng_uniform(rng, -ex, ex);
            s->pos[1] = stress_rng_uniform(rng, -ey, ey);
            if (wld_floor((void *)w, s->pos[0], s->pos[1], &depth, n, &mat) && depth > 5 &&
                depth < 300)
                break;
        }
        if (stress_rng_next(rng) & 1)
            s->pos[2] = depth - stress_rng_uniform(rng, 1.0, 12);
        else
            s->pos[2] = stress_rng_uniform(rng, 0.5, 8);
        if (s->pos[2] < 0.5)
            s->pos[2] = 0.5;
        break;
    }
    default:
        s->pos[2] = stress_rng_uniform(rng, 0.5, 20);
        break;
    }
}

/* One vehicle's record of one kind of violation in the current pass. */
typedef struct viol_rec {
    long samples;
    double t_first, worst;
} viol_rec;

static void add_viol(stress_pass *t, viol_rec *rec, int kind, double amount, double time)
{
    stress_viol_total *v = &t->v[kind];
    viol_rec *r = &rec[kind];
    v->count++;
    if (r->samples++ == 0) {
        v->vehicles++;
        r->t_first = time;
    }
    if (amount > r->worst)
        r->worst = amount;
    if (amount > v->worst)
        v->worst = amount;
}

static void trace_vehicle(double time, int kind, const dyn_state *s, const dyn_command *c,
                          const dyn_forces *fo)
{
    double ph, th, ps;
    dyn_state_euler(s, &ph, &th, &ps);
    fprintf(stderr, "trace t %.2f prog %d pos %.3f %.3f %.3f att %.1f %.1f %.1f nu "
                    "%.3f %.3f %.3f %.3f %.3f %.3f feats %x n %d",
            time, kind, s->pos[0], s->pos[1], s->pos[2], ph / DYN_DEG, th / DYN_DEG,
            ps / DYN_DEG, s->nu[0], s->nu[1], s->nu[2], s->nu[3], s->nu[4], s->nu[5],
            fo->contacts.features, fo->contacts.count);
    fprintf(stderr, " act %.3f %.3f %.3f %.3f %.1f cmd %.3f %.3f %.3f %.3f %.1f", s->act[0],
            s->act[1], s->act[2], s->act[3], s->act[4], c->act[0], c->act[1], c->act[2],
            c->act[3], c->act[4]);
    for (int k = 0; k < fo->contacts.kept; k++)
        fprintf(stderr, " [%s %s d %.3f v %.2f F %.0f pt %d]",
                dyn_feature_name((dyn_feature)fo->contacts.c[k].feature),
                dyn_material_name((dyn_material)fo->contacts.c[k].material),
                fo->contacts.c[k].depth, fo->contacts.c[k].speed, fo->contacts.c[k].force,
                fo->contacts.c[k].body_point);
    fprintf(stderr, "\n   parts:");
    for (int a = 0; a < DYN_AXIS_COUNT; a++) {
        fprintf(stderr, " |");
        for (int q = 0; q < DYN_PART_COUNT; q++)
            fprintf(stderr, " %.0f", fo->part[a][q]);
    }
    fprintf(stderr, "\n");
}

/* Contacts begun in this step (forces at its start), by material. */
static void count_contacts(stress_pass *t, veh_prog *p, const dyn_contact_set *cs)
{
    const unsigned fresh = cs->features & ~p->prev_features;
    p->prev_features = cs->features;
    if (!fresh)
        return;
    for (int fe = 0; fe < DYN_FEAT_COUNT; fe++) {
        if (!(fresh & (1u << fe)))
            continue;
        int mat = fe == DYN_FEAT_SURFACE ? DYN_MAT_SURFACE
                  : fe == DYN_FEAT_FLOOR ? DYN_MAT_SAND
                                         : DYN_MAT_CONCRETE;
        for (int c = 0; c < cs->kept; c++)
            if (cs->c[c].feature == fe) {
                mat = cs->c[c].material;
                break;
            }
        t->contacts[mat]++;
    }
}

/* Energy while coasting, fully submerged and touching nothing: no input,
 * so it may only fall. */
static void check_energy(stress_pass *t, viol_rec *rec, veh_prog *p, const wld_world *w,
                         const dyn_vehicle *v, const dyn_state *s, const dyn_contact_set *cs,
                         const dyn_extent *ex, double time, long index)
{
    if (p->kind != PROG_COAST || time < p->coast_from)
        return;
    double bf[3], bm[3], frac = 1;
    if (w->env.surface)
        dyn_buoyancy_stations(v, s, bf, bm, &frac);
    /* Forward motion only: going astern the textbook coefficients (Muq, Nr
     * ... fitted for u > 0) anti-damp and feed pitch and yaw from the surge
     * energy, in the open world too (docs/constraints.md): not a constraint
     * fault. */
    const int clear = frac == 1 && cs->count == 0 && ex->beyond_wall <= 0 &&
                      ex->below_floor <= 0 && s->nu[0] > 0;
    if (!clear) {
        p->energy_on = 0;
        return;
    }
    const double e = dyn_mechanical_energy(v, s);
    if (!p->energy_on) {
        p->energy_on = 1;
        p->energy0 = e;
        p->ke0 = dyn_kinetic_energy(&v->mass_matrix[0][0], s->nu);
    } else if (e - p->energy0 > ENERGY_REL * p->ke0 + ENERGY_ABS) {
        add_viol(t, rec, STRESS_V_ENERGY, e - p->energy0, time);
        if (getenv("AUVSIM_STRESS_DEBUG"))
            fprintf(stderr, "energy: vehicle %ld t %.1f E-E0 %.1f J KE0 %.1f z %.3f u %.3f\n",
                    index, time, e - p->energy0, p->ke0, s->pos[2], s->nu[0]);
    }
}

/* --missions: vehicle i's next seeded mission from where it is (between
 * steps, on the calling thread). A mission that cannot be made is reported
 * and the vehicle's pilot left done (it coasts). Returns 0 or -1. */
static int start_mission(const wld_world *w, const dyn_vehicle *v, veh_prog *p,
                         const dyn_state *s, double seconds, double dt, gnc_mission *m,
                         gnc_pilot *pilot)
{
    gnc_error err;
    gnc_mission_free(m);
    p->kind = PROG_STRAIGHT; /* never the coasting energy check */
    if (stress_mission_make(w, v, &p->rng, s, seconds > 60 ? seconds : 60, m, &err) != 0 ||
        gnc_pilot_init(pilot, m, v, &w->env, dt, 10, -1, &err) != 0) {
        fprintf(stderr, "auvsim stress: mission: %s\n", err.msg);
        pilot->phase = GNC_PHASE_DONE;
        return -1;
    }
    return 0;
}

/* One pass of the campaign's vehicles [r->first, r->first + r->count) at
 * step dt. Each vehicle's program and start come from the seed and its
 * campaign index alone. */
static int run_pass(const wld_world *w, const dyn_vehicle *v, int pass_no, double dt,
                    long workers, stress_result *r, net_link *dis, double scale)
{
    const stress_campaign *c = &r->c;
    stress_pass *t = &r->pass[pass_no];
    const long nveh = r->count;
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.count = (int)nveh;
    d.mode = ENG_MODE_AUTO;
    d.workers = (int)workers;
    d.integrator = DYN_RK4;
    d.dt = dt;
    d.env = w->env;
    /* --missions: each vehicle's own pilot, run inside the fleet step. */
    gnc_pilot *pilots = c->missions ? calloc((size_t)nveh, sizeof *pilots) : NULL;
    gnc_mission *missions = c->missions ? calloc((size_t)nveh, sizeof *missions) : NULL;
    if (c->missions && (!pilots || !missions)) {
        fprintf(stderr, "auvsim stress: out of memory\n");
        free(pilots);
        free(missions);
        return -1;
    }
    if (c->missions) {
        d.control = gnc_fleet_control;
        d.control_ctx = pilots;
    }
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f) {
        fprintf(stderr, "auvsim stress: %s\n", err.msg);
        return -1;
    }
    snprintf(t->mode, sizeof t->mode, "%s", eng_mode_name(eng_fleet_mode(f)));
    t->threads = eng_fleet_threads(f);
    veh_prog *prog = calloc((size_t)nveh, sizeof *prog);
    viol_rec *rec = calloc((size_t)nveh * STRESS_V_COUNT, sizeof *rec);
    if (!prog || !rec) {
        fprintf(stderr, "auvsim stress: out of memory\n");
        free(prog);
        free(rec);
        eng_fleet_destroy(f);
        return -1;
    }
    dyn_state *st = eng_fleet_states(f);
    dyn_command *cmd = eng_fleet_commands(f);
    const uint64_t seed = (uint64_t)c->seed;
    for (long i = 0; i < nveh; i++) {
        const uint64_t index = (uint64_t)(r->first + i);
        prog[i].rng = seed * 0x100000001b3ULL ^ (index + 1) * 0x9e3779b97f4a7c15ULL;
        initial_state(w, v, &prog[i].rng, &st[i]);
        if (c->missions) {
            if (start_mission(w, v, &prog[i], &st[i], c->seconds, dt, &missions[i], &pilots[i]))
                break;
            pilots[i].floor_known = &eng_fleet_forces(f)[i].floor; /* the altimeter's floor */
            continue;
        }
        new_segment(&prog[i], v, 0, &cmd[i]);
        t->clipped += dyn_command_clipped_count(v, &cmd[i]);
    }
    const long nsteps = lround(c->seconds / dt);
    const double top_limit = -(w->env.freeboard + TOL_SURFACE);
    const double tol_silt = c->tol_floor == TOL_FLOOR ? TOL_FLOOR_SILT : c->tol_floor;
    /* AUVSIM_STRESS_TRACE=i: vehicle i's (campaign index) state, contacts
     * and forces by part at every step, on stderr (for finding the cause of
     * a violation; with --only i it runs alone). */
    const char *trace_s = getenv("AUVSIM_STRESS_TRACE");
    const long trace = trace_s ? atol(trace_s) - r->first : -1;
    const double t0 = now_s();
    for (long k = 0; k < nsteps; k++) {
        if (k % WLD_LOOK_AHEAD_STEPS == 0)
            wld_look_ahead(w, st, (int)nveh, WLD_LOOK_AHEAD_S);
        eng_fleet_step(f);
        const double time = (double)(k + 1) * dt;
        const dyn_forces *fo = eng_fleet_forces(f);
        for (long i = 0; i < nveh; i++) {
            veh_prog *p = &prog[i];
            viol_rec *vr = &rec[i * STRESS_V_COUNT];
            stress_dis_vehicle(dis, (int)i, time, &st[i], &fo[i].contacts, p->prev_features,
                               eng_fleet_frozen_reason(f, (int)i) != NULL);
            if (eng_fleet_frozen_reason(f, (int)i)) {
                if (vr[STRESS_V_NONFINITE].samples == 0) {
                    add_viol(t, vr, STRESS_V_NONFINITE, 1, time);
                    fprintf(stderr, "auvsim stress: vehicle %ld frozen at t = %g s (program %d): %s\n",
                            r->first + i, time, p->kind, eng_fleet_frozen_reason(f, (int)i));
                }
                continue;
            }
            if (trace == i)
                trace_vehicle(time, p->kind, &st[i], &cmd[i], &fo[i]);
            const dyn_contact_set *cs = &fo[i].contacts;
            count_contacts(t, p, cs);
            dyn_extent ex;
            dyn_vehicle_extent(v, &st[i], &w->env, &ex);
            if (ex.beyond_wall > c->tol_wall)
                add_viol(t, vr, STRESS_V_WALL, ex.beyond_wall, time);
            const double ftol = ex.floor_material == DYN_MAT_SILT ? tol_silt : c->tol_floor;
            if (ex.below_floor > ftol)
                add_viol(t, vr, STRESS_V_FLOOR, ex.below_floor, time);
            if (w->env.surface && ex.z_top < top_limit)
                add_viol(t, vr, STRESS_V_SURFACE, -ex.z_top - w->env.freeboard, time);
            check_energy(t, vr, p, w, v, &st[i], cs, &ex, time, r->first + i);
            if (c->missions) {
                if (pilots[i].phase == GNC_PHASE_DONE) {
                    start_mission(w, v, p, &st[i], c->seconds - time, dt, &missions[i],
                                  &pilots[i]);
                    pilots[i].floor_known = &fo[i].floor;
                }
            } else if (time >= p->seg_end) {
                new_segment(p, v, time, &cmd[i]);
                t->clipped += dyn_command_clipped_count(v, &cmd[i]);
            }
        }
        if (scale > 0) /* --time-scale: wait here, between steps, for the wall clock */
            pace_until(t0 + time / scale);
    }
    t->wall_s += now_s() - t0;
    t->steps += nsteps * nveh;
    t->vehicle_s += (double)nsteps * dt * (double)nveh;
    int rc = 0;
    for (long i = 0; i < nveh; i++) {
        t->digest += stress_vehicle_digest(r->first + i, &st[i]);
        for (int q = 0; q < STRESS_V_COUNT && rc == 0; q++) {
            const viol_rec *vr = &rec[i * STRESS_V_COUNT + q];
            if (vr->samples == 0)
                continue;
            stress_violation sv = {pass_no + 1, q, r->first + i, vr->t_first, vr->worst,
                                   vr->samples};
            rc = stress_result_add_violation(r, &sv);
        }
    }
    if (rc)
        fprintf(stderr, "auvsim stress: out of memory\n");
    free(prog);
    free(rec);
    eng_fleet_destroy(f);
    if (missions)
        for (long i = 0; i < nveh; i++)
            gnc_mission_free(&missions[i]);
    free(missions);
    free(pilots);
    return rc;
}

/* "K/N" with 1 <= K <= N. */
static int parse_shard(const char *text, int *k, int *n)
{
    char *end;
    errno = 0;
    long a = strtol(text, &end, 10);
    if (end == text || *end != '/' || errno)
        return -1;
    const char *q = end + 1;
    long b = strtol(q, &end, 10);
    if (end == q || *end != '\0' || errno || b < 1 || b > 1000000 || a < 1 || a > b)
        return -1;
    *k = (int)a;
    *n = (int)b;
    return 0;
}

static int cmd_stress_merge(int argc, char **argv)
{
    const char *out = NULL;
    const cli_flag flags[] = {
        {"--out", "F", &out, "also write the merged results as one JSON file"},
    };
    const char *usage = "auvsim stress merge SHARD.json... [--out F.json]";
    enum { MAX_SHARDS = 100000 };
    static const char *pos[MAX_SHARDS];
    int npos;
    int rc = cli_parse(argc, argv, 2, usage, flags, (int)(sizeof flags / sizeof flags[0]), pos,
                       MAX_SHARDS, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (npos == 0) {
        fprintf(stderr, "auvsim stress merge: name the shard files (F.json ...)\n");
        cli_print_usage(stderr, usage, flags, (int)(sizeof flags / sizeof flags[0]));
        return CLI_USAGE;
    }
    stress_result r;
    char msg[1200];
    if (stress_merge(pos, npos, &r, msg, sizeof msg) != 0) {
        fprintf(stderr, "%s\n", msg);
        return CLI_BAD_INPUT;
    }
    if (out && stress_write_json(out, &r, msg, sizeof msg) != 0) {
        fprintf(stderr, "%s\n", msg);
        stress_result_free(&r);
        return CLI_BAD_INPUT;
    }
    stress_print_table(stdout, &r, -1);
    long total = 0;
    for (int k = 0; k < r.c.passes; k++)
        for (int q = 0; q < STRESS_V_COUNT; q++)
            total += r.pass[k].v[q].count;
    stress_result_free(&r);
    return total ? CLI_BAD_INPUT : CLI_OK;
}

int cmd_stress(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "merge") == 0)
        return cmd_stress_merge(argc, argv);
    const char *vehicles = NULL, *seconds = NULL, *seed_s = NULL, *world = NULL, *dt_s = NULL,
               *workers_s = NULL, *vehicle = NULL, *shard_s = NULL, *out = NULL, *only_s = NULL,
               *tol_s = NULL, *missions_s = NULL, *scale_s = NULL, *verbose_s = NULL;
    cli_dis_opts dis_o;
    const cli_flag base[] = {
        {"--vehicles", "N", &vehicles, "vehicles in the campaign (1 .. 100000)"},
        {"--seconds", "S", &seconds, "simulated seconds per vehicle and pass"},
        {"--seed", "K", &seed_s, "seed of the random command programs (same seed, same table)"},
        {"--world", "W", &world, "pool (default) | bay | sea | terrain:FILE"},
        {"--dt", "S", &dt_s,
         "also run a second pass at this step (the first is at the largest step the "
         "world allows, the thesis's 0.1 s)"},
        {"--workers", "N", &workers_s, "fleet threads besides the caller (default: the cores)"},
        {"--vehicle", "F", &vehicle, "vehicle file (default: the built-in NPS AUV II)"},
        {"--shard", "K/N", &shard_s,
         "run only shard K of N (1 <= K <= N) of the campaign's vehicles (docs/campaigns.md)"},
        {"--out", "F.json", &out,
         "write the results (every count, every violating vehicle, the digest) as JSON, for "
         "`auvsim stress merge`"},
        {"--only", "I", &only_s, "run the campaign's vehicle I alone (0-based), as printed "
                                 "with a violation"},
        {"--missions", NULL, &missions_s,
         "each vehicle flies its own seeded random missions under its autopilot (gnc/), a "
         "new one whenever one ends, instead of random command programs"},
        {"--tolerance", "M", &tol_s,
         "floor and wall tolerance, m (default 0.05; silt 0.5), e.g. to qualify tighter"},
        {"--time-scale", "X", &scale_s,
         "0 = as fast as possible (default); X = X times real time (0.01 to 1000), e.g. 1 "
         "with --dis to fly the fleet in a live exercise"},
        {"--verbose", NULL, &verbose_s, "with --dis: say the exercise, entity ids and origin"},
    };
    enum { NBASE = sizeof base / sizeof base[0] };
    cli_flag flags[NBASE + CLI_DIS_NFLAGS];
    memcpy(flags, base, sizeof base);
    cli_dis_flags(&dis_o, flags + NBASE);
    const int nflags = NBASE + CLI_DIS_NFLAGS;
    const char *usage = "auvsim stress --vehicles N --seconds S --seed K [--world W] [--dt S] "
                        "[--shard K/N --out F.json] [--only I] [--time-scale X] "
                        "[--dis HOST:PORT ...]\n"
                        "       auvsim stress merge SHARD.json... [--out F.json]";
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, usage, flags, nflags, pos, 0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (!vehicles || !seconds || !seed_s) {
        fprintf(stderr, "auvsim stress: --vehicles, --seconds and --seed are required\n");
        cli_print_usage(stderr, usage, flags, nflags);
        return CLI_USAGE;
    }
    long nveh, seed, workers = -1, only = -1;
    double secs, dt2 = 0, tol = TOL_FLOOR;
    if (cli_int("--vehicles", vehicles, &nveh) || cli_double("--seconds", seconds, &secs) ||
        cli_int("--seed", seed_s, &seed))
        return CLI_USAGE;
    if (workers_s && cli_int("--workers", workers_s, &workers))
        return CLI_USAGE;
    if (nveh < 1 || nveh > 100000 || !(secs > 0)) {
        fprintf(stderr, "auvsim stress: need 1 .. 100000 vehicles and seconds > 0\n");
        return CLI_USAGE;
    }
    if (secs > 1e7) {
        fprintf(stderr, "auvsim stress: --seconds %g: at most 1e7 s (115 days) a vehicle\n", secs);
        return CLI_USAGE;
    }
    int shard_k = 1, shard_n = 1;
    if (shard_s && parse_shard(shard_s, &shard_k, &shard_n) != 0) {
        fprintf(stderr, "auvsim stress: --shard '%s': expected K/N with 1 <= K <= N\n", shard_s);
        return CLI_USAGE;
    }
    if (shard_n > nveh) {
        fprintf(stderr, "auvsim stress: --shard %s: %d shards of %ld vehicles would leave some "
                        "empty\n",
                shard_s, shard_n, nveh);
        return CLI_USAGE;
    }
    if (only_s && (cli_int("--only", only_s, &only) || only >= nveh)) {
        fprintf(stderr, "auvsim stress: --only %s: a vehicle index 0 .. %ld\n", only_s, nveh - 1);
        return CLI_USAGE;
    }
    if (only_s && shard_s) {
        fprintf(stderr, "auvsim stress: --only and --shard exclude each other\n");
        return CLI_USAGE;
    }
    if (tol_s && (cli_double("--tolerance", tol_s, &tol) || !(tol > 0) || tol > 10)) {
        fprintf(stderr, "auvsim stress: --tolerance %s: metres, in (0, 10]\n", tol_s);
        return CLI_USAGE;
    }
    double scale = 0;
    if (scale_s && (cli_double("--time-scale", scale_s, &scale) ||
                    (scale != 0 && !(scale >= 0.01 && scale <= 1000)))) {
        fprintf(stderr, "auvsim stress: --time-scale %s: use 0.01 to 1000, or 0\n", scale_s);
        return CLI_USAGE;
    }
    if (dis_o.addr && (shard_s || only_s)) {
        fprintf(stderr, "auvsim stress: --dis publishes a whole campaign: not with %s\n",
                shard_s ? "--shard" : "--only");
        return CLI_USAGE;
    }
    if (world && strcmp(world, "open") == 0) {
        fprintf(stderr, "auvsim stress: the open world has no constraints to stress; use pool, "
                        "bay, sea or terrain:FILE\n");
        return CLI_USAGE;
    }
    static dyn_vehicle v;
    if (cli_load_vehicle("auvsim stress", vehicle, &v) != 0)
        return CLI_BAD_INPUT;
    static wld_world w;
    char msg[1200];
    int wrc = wld_open(&w, world ? world : "pool", &v, NULL, msg, sizeof msg);
    if (wrc) {
        fprintf(stderr, "auvsim stress: --world: %s\n", msg);
        return wrc == 2 ? CLI_USAGE : CLI_BAD_INPUT;
    }
    if (w.warning[0])
        fprintf(stderr, "%s\n", w.warning);
    const double dt1 = dyn_env_max_dt(&w.env, DYN_RK4);
    if (dt_s) {
        if (cli_double("--dt", dt_s, &dt2) || !(dt2 > 0) || dt2 > dt1 * (1 + 1e-12)) {
            fprintf(stderr, "auvsim stress: --dt must be in (0, %g] s in this world\n", dt1);
            wld_close(&w);
            return CLI_USAGE;
        }
    }
    static stress_result r;
    memset(&r, 0, sizeof r);
    stress_campaign *c = &r.c;
    snprintf(c->world, sizeof c->world, "%s", w.name);
    snprintf(c->vehicle_file, sizeof c->vehicle_file, "%s", vehicle ? vehicle : "");
    c->vehicle_hash = stress_vehicle_hash(&v);
    c->vehicles = nveh;
    c->seconds = secs;
    c->seed = seed;
    c->passes = dt_s ? 2 : 1;
    c->dt[0] = dt1;
    c->dt[1] = dt2;
    c->tol_floor = c->tol_wall = tol;
    if (!tol_s)
        c->tol_wall = TOL_WALL;
    c->freeboard = w.env.freeboard;
    c->missions = missions_s != NULL;
    r.shard_k = shard_k;
    r.shard_n = shard_n;
    if (only >= 0) {
        r.first = only;
        r.count = 1;
    } else {
        stress_shard_range(nveh, shard_k, shard_n, &r.first, &r.count);
    }
    /* --dis: the first pass's fleet is the exercise's (entities 1..N); the
     * link leaves the exercise when that pass ends. */
    net_link *dis = NULL;
    rc = stress_dis_open(&dis_o, &w, &v, nveh, verbose_s != NULL, &dis);
    if (rc) {
        wld_close(&w);
        return rc;
    }
    for (int k = 0; k < c->passes; k++) {
        int prc = run_pass(&w, &v, k, c->dt[k], workers, &r, k == 0 ? dis : NULL, scale);
        if (k == 0 && dis) {
            prc = cli_dis_close("auvsim stress", dis) != 0 ? -1 : prc;
            dis = NULL;
        }
        if (prc != 0) {
            cli_dis_close("auvsim stress", dis);
            wld_close(&w);
            stress_result_free(&r);
            return CLI_BAD_INPUT;
        }
    }
    wld_close(&w);
    /* By pass, vehicle and kind, as the merge sorts them. */
    long total = 0;
    for (int k = 0; k < c->passes; k++)
        for (int q = 0; q < STRESS_V_COUNT; q++)
            total += r.pass[k].v[q].count;
    rc = total ? CLI_BAD_INPUT : CLI_OK;
    if (out && stress_write_json(out, &r, msg, sizeof msg) != 0) {
        fprintf(stderr, "%s\n", msg);
        rc = CLI_BAD_INPUT;
    }
    stress_print_table(stdout, &r, only);
    stress_result_free(&r);
    return rc;
}
