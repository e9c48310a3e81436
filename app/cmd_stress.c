/* SPDX-License-Identifier: MIT
 * auvsim stress: N vehicles through the engine's fleet with seeded random
 * command programs made to break the constraints (full rudder and planes,
 * rpm reversals, dives into the floor, climbs through the surface, head-on
 * wall runs, grazing contacts, coasting), counting violations
 * (docs/constraints.md, "The stress test"). Same seed, same table (all but
 * the timing columns). */
#include "cli_util.h"
#include "wld.h"

#include "dyn.h"
#include "eng.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Tolerances of the checks (docs/constraints.md derives the contact
 * penetrations at the top speed they cover). */
#define TOL_WALL 0.25      /* m beyond a pool wall */
#define TOL_FLOOR 0.25     /* m below a sand, rock or concrete floor */
#define TOL_FLOOR_SILT 0.5 /* m into silt, which is made to let the hull sink in */
#define TOL_SURFACE 0.05   /* m above the freeboard */
#define ENERGY_REL 0.05    /* energy may not grow by more than 5 % of the kinetic */
#define ENERGY_ABS 50.0    /* ... plus 50 J, while coasting */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* splitmix64: the stress test's own generator (no rand()). */
static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double rng_uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * ((double)(rng_next(s) >> 11) * 0x1.0p-53);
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

typedef struct viol {
    long count;    /* violating samples */
    long vehicles; /* vehicles with at least one */
    double worst;
} viol;

enum { V_FLOOR, V_WALL, V_SURFACE, V_NONFINITE, V_ENERGY, V_COUNT };
static const char *const viol_names[V_COUNT] = {"below the floor", "outside a wall",
                                                "above the surface", "non-finite (frozen)",
                                                "energy growth"};

typedef struct stress_totals {
    long contacts[DYN_MAT_COUNT];
    viol v[V_COUNT];
    double vehicle_s;
    long steps;
    double wall_s;
    long clipped;
    uint64_t digest;
    char mode[64];
    int threads;
} stress_totals;

static void new_segment(veh_prog *p, const dyn_vehicle *v, double t, dyn_command *c)
{
    p->kind = (int)(rng_next(&p->rng) % PROG_COUNT);
    p->seg_end = t + rng_uniform(&p->rng, 2, 20);
    const double fin = 20 * DYN_DEG, rpm = v->act_max[DYN_ACT_RPM];
    const double sgn = (rng_next(&p->rng) & 1) ? 1 : -1;
    memset(c, 0, sizeof *c);
    switch (p->kind) {
    case PROG_FULL_TURN:
        c->act[DYN_ACT_RUDDER] = sgn * fin;
        c->act[DYN_ACT_STERN] = rng_uniform(&p->rng, -fin, fin);
        c->act[DYN_ACT_BOW_PORT] = c->act[DYN_ACT_BOW_STBD] = rng_uniform(&p->rng, -fin, fin);
        c->act[DYN_ACT_RPM] = rpm;
        break;
    case PROG_RPM_REVERSE:
        c->act[DYN_ACT_RPM] = -sgn * rpm;
        c->act[DYN_ACT_RUDDER] = rng_uniform(&p->rng, -fin, fin);
        p->seg_end = t + rng_uniform(&p->rng, 1, 6);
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
        c->act[DYN_ACT_RUDDER] = rng_uniform(&p->rng, -5, 5) * DYN_DEG;
        c->act[DYN_ACT_STERN] = rng_uniform(&p->rng, -5, 5) * DYN_DEG;
        c->act[DYN_ACT_RPM] = rng_uniform(&p->rng, 0.5, 1) * rpm;
        break;
    case PROG_COAST:
        break;
    default: /* PROG_WILD */
        for (int a = 0; a < DYN_ACT_RPM; a++)
            c->act[a] = rng_uniform(&p->rng, -30, 30) * DYN_DEG;
        c->act[DYN_ACT_BOW_STBD] = c->act[DYN_ACT_BOW_PORT];
        c->act[DYN_ACT_RPM] = rng_uniform(&p->rng, -2000, 2000);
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
    dyn_state_set_euler(s, 0, rng_uniform(rng, -0.2, 0.2), rng_uniform(rng, -DYN_PI, DYN_PI));
    s->nu[0] = rng_uniform(rng, 0, 1.9);
    s->act[DYN_ACT_RPM] = s->nu[0] * 795.7747;
    if (s->act[DYN_ACT_RPM] > v->act_max[DYN_ACT_RPM])
        s->act[DYN_ACT_RPM] = v->act_max[DYN_ACT_RPM];
    const double half = v->p[DYN_P_L] / 2 + 0.5;
    switch (w->kind) {
    case WLD_POOL:
        s->pos[0] = rng_uniform(rng, -DYN_POOL_LENGTH_M / 2 + half, DYN_POOL_LENGTH_M / 2 - half);
        s->pos[1] = rng_uniform(rng, -DYN_POOL_WIDTH_M / 2 + half, DYN_POOL_WIDTH_M / 2 - half);
        s->pos[2] = rng_uniform(rng, 0.5, DYN_POOL_DEPTH_M - 0.5);
        dyn_state_set_euler(s, 0, 0, rng_uniform(rng, -DYN_PI, DYN_PI));
        break;
    case WLD_FLOOR: {
        const ter_grid *g = &w->grid;
        const double ex = (g->rows - 1) * g->dy * 0.45, ey = (g->cols - 1) * g->dx * 0.45;
        double depth = 50, n[3];
        int mat;
        for (int tries = 0; tries < 200; tries++) {
            s->pos[0] = rng_uniform(rng, -ex, ex);
            s->pos[1] = rng_uniform(rng, -ey, ey);
            if (wld_floor((void *)w, s->pos[0], s->pos[1], &depth, n, &mat) && depth > 5 &&
                depth < 300)
                break;
        }
        if (rng_next(rng) & 1)
            s->pos[2] = depth - rng_uniform(rng, 1.0, 12);
        else
            s->pos[2] = rng_uniform(rng, 0.5, 8);
        if (s->pos[2] < 0.5)
            s->pos[2] = 0.5;
        break;
    }
    default:
        s->pos[2] = rng_uniform(rng, 0.5, 20);
        break;
    }
}

static void add_viol(stress_totals *t, int kind, double amount, unsigned *flags)
{
    viol *v = &t->v[kind];
    v->count++;
    if (!(*flags & (1u << kind))) {
        *flags |= 1u << kind;
        v->vehicles++;
    }
    if (amount > v->worst)
        v->worst = amount;
}

static int run_pass(const wld_world *w, const dyn_vehicle *v, long nveh, double seconds,
                    uint64_t seed, double dt, long workers, stress_totals *t)
{
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.count = (int)nveh;
    d.mode = ENG_MODE_AUTO;
    d.workers = (int)workers;
    d.integrator = DYN_RK4;
    d.dt = dt;
    d.env = w->env;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f) {
        fprintf(stderr, "auvsim stress: %s\n", err.msg);
        return -1;
    }
    snprintf(t->mode, sizeof t->mode, "%s", eng_mode_name(eng_fleet_mode(f)));
    t->threads = eng_fleet_threads(f);
    veh_prog *prog = calloc((size_t)nveh, sizeof *prog);
    unsigned *flags = calloc((size_t)nveh, sizeof *flags);
    if (!prog || !flags) {
        fprintf(stderr, "auvsim stress: out of memory\n");
        free(prog);
        free(flags);
        eng_fleet_destroy(f);
        return -1;
    }
    dyn_state *st = eng_fleet_states(f);
    dyn_command *cmd = eng_fleet_commands(f);
    for (long i = 0; i < nveh; i++) {
        prog[i].rng = seed * 0x100000001b3ULL ^ (uint64_t)(i + 1) * 0x9e3779b97f4a7c15ULL;
        initial_state(w, v, &prog[i].rng, &st[i]);
        new_segment(&prog[i], v, 0, &cmd[i]);
        t->clipped += dyn_command_clipped_count(v, &cmd[i]);
    }
    const long nsteps = lround(seconds / dt);
    const double top_limit = -(w->env.freeboard + TOL_SURFACE);
    /* AUVSIM_STRESS_TRACE=i: vehicle i's state, contacts and forces by part
     * at every step, on stderr (for finding the cause of a violation). */
    const char *trace_s = getenv("AUVSIM_STRESS_TRACE");
    const long trace = trace_s ? atol(trace_s) : -1;
    const double t0 = now_s();
    for (long k = 0; k < nsteps; k++) {
        eng_fleet_step(f);
        const double time = (double)(k + 1) * dt;
        const dyn_forces *fo = eng_fleet_forces(f);
        for (long i = 0; i < nveh; i++) {
            veh_prog *p = &prog[i];
            if (eng_fleet_frozen_reason(f, (int)i)) {
                if (!(flags[i] & (1u << V_NONFINITE))) {
                    add_viol(t, V_NONFINITE, 1, &flags[i]);
                    fprintf(stderr, "auvsim stress: vehicle %ld frozen at t = %g s (program %d): %s\n",
                            i, time, p->kind, eng_fleet_frozen_reason(f, (int)i));
                }
                continue;
            }
            if (trace == i) {
                double ph, th, ps;
                dyn_state_euler(&st[i], &ph, &th, &ps);
                fprintf(stderr, "trace t %.2f prog %d pos %.3f %.3f %.3f att %.1f %.1f %.1f nu "
                        "%.3f %.3f %.3f %.3f %.3f %.3f feats %x n %d",
                        time, p->kind, st[i].pos[0], st[i].pos[1], st[i].pos[2], ph / DYN_DEG,
                        th / DYN_DEG, ps / DYN_DEG, st[i].nu[0], st[i].nu[1], st[i].nu[2],
                        st[i].nu[3], st[i].nu[4], st[i].nu[5], fo[i].contacts.features,
                        fo[i].contacts.count);
                fprintf(stderr, " act %.3f %.3f %.3f %.3f %.1f cmd %.3f %.3f %.3f %.3f %.1f",
                        st[i].act[0], st[i].act[1], st[i].act[2], st[i].act[3], st[i].act[4],
                        cmd[i].act[0], cmd[i].act[1], cmd[i].act[2], cmd[i].act[3],
                        cmd[i].act[4]);
                for (int c = 0; c < fo[i].contacts.kept; c++)
                    fprintf(stderr, " [%s %s d %.3f v %.2f F %.0f pt %d]",
                            dyn_feature_name((dyn_feature)fo[i].contacts.c[c].feature),
                            dyn_material_name((dyn_material)fo[i].contacts.c[c].material),
                            fo[i].contacts.c[c].depth, fo[i].contacts.c[c].speed,
                            fo[i].contacts.c[c].force, fo[i].contacts.c[c].body_point);
                fprintf(stderr, "\n   parts:");
                for (int a = 0; a < DYN_AXIS_COUNT; a++) {
                    fprintf(stderr, " |");
                    for (int q = 0; q < DYN_PART_COUNT; q++)
                        fprintf(stderr, " %.0f", fo[i].part[a][q]);
                }
                fprintf(stderr, "\n");
            }
            /* Contacts begun in this step (forces at its start). */
            const dyn_contact_set *cs = &fo[i].contacts;
            const unsigned fresh = cs->features & ~p->prev_features;
            p->prev_features = cs->features;
            if (fresh)
                for (int fe = 0; fe < DYN_FEAT_COUNT; fe++)
                    if (fresh & (1u << fe)) {
                        int mat = fe == DYN_FEAT_SURFACE ? DYN_MAT_SURFACE
                                  : fe == DYN_FEAT_FLOOR  ? DYN_MAT_SAND
                                                          : DYN_MAT_CONCRETE;
                        for (int c = 0; c < cs->kept; c++)
                            if (cs->c[c].feature == fe) {
                                mat = cs->c[c].material;
                                break;
                            }
                        t->contacts[mat]++;
                    }
            dyn_extent ex;
            dyn_vehicle_extent(v, &st[i], &w->env, &ex);
            if (ex.beyond_wall > TOL_WALL)
                add_viol(t, V_WALL, ex.beyond_wall, &flags[i]);
            const double ftol = ex.floor_material == DYN_MAT_SILT ? TOL_FLOOR_SILT : TOL_FLOOR;
            if (ex.below_floor > ftol)
                add_viol(t, V_FLOOR, ex.below_floor, &flags[i]);
            if (w->env.surface && ex.z_top < top_limit)
                add_viol(t, V_SURFACE, -ex.z_top - w->env.freeboard, &flags[i]);
            /* Energy while coasting, fully submerged and touching nothing:
             * no input, so it may only fall. */
            if (p->kind == PROG_COAST && time >= p->coast_from) {
                double bf[3], bm[3], frac = 1;
                if (w->env.surface)
                    dyn_buoyancy_stations(v, &st[i], bf, bm, &frac);
                /* Forward motion only: going astern the textbook
                 * coefficients (Muq, Nr ... fitted for u > 0) anti-damp and
                 * feed pitch and yaw from the surge energy, in the open
                 * world too (docs/constraints.md): not a constraint fault. */
                const int clear = frac == 1 && cs->count == 0 && ex.beyond_wall <= 0 &&
                                  ex.below_floor <= 0 && st[i].nu[0] > 0;
                if (!clear) {
                    p->energy_on = 0;
                } else {
                    const double e = dyn_mechanical_energy(v, &st[i]);
                    if (!p->energy_on) {
                        p->energy_on = 1;
                        p->energy0 = e;
                        p->ke0 = dyn_kinetic_energy(&v->mass_matrix[0][0], st[i].nu);
                    } else if (e - p->energy0 > ENERGY_REL * p->ke0 + ENERGY_ABS) {
                        add_viol(t, V_ENERGY, e - p->energy0, &flags[i]);
                        if (getenv("AUVSIM_STRESS_DEBUG"))
                            fprintf(stderr, "energy: vehicle %ld t %.1f E-E0 %.1f J KE0 %.1f "
                                    "z %.3f nu %.3f %.3f %.3f %.3f %.3f %.3f act %.3f %.3f %.1f\n",
                                    i, time, e - p->energy0, p->ke0, st[i].pos[2], st[i].nu[0],
                                    st[i].nu[1], st[i].nu[2], st[i].nu[3], st[i].nu[4],
                                    st[i].nu[5], st[i].act[0], st[i].act[1], st[i].act[4]);
                    }
                }
            }
            if (time >= p->seg_end) {
                new_segment(p, v, time, &cmd[i]);
                t->clipped += dyn_command_clipped_count(v, &cmd[i]);
            }
        }
    }
    t->wall_s += now_s() - t0;
    t->steps += nsteps * nveh;
    t->vehicle_s += (double)nsteps * dt * (double)nveh;
    t->digest ^= eng_fleet_hash(f);
    free(prog);
    free(flags);
    eng_fleet_destroy(f);
    return 0;
}

int cmd_stress(int argc, char **argv)
{
    const char *vehicles = NULL, *seconds = NULL, *seed_s = NULL, *world = NULL, *dt_s = NULL,
               *workers_s = NULL, *vehicle = NULL;
    const cli_flag flags[] = {
        {"--vehicles", "N", &vehicles, "vehicles in the fleet (1 .. 100000)"},
        {"--seconds", "S", &seconds, "simulated seconds per vehicle and pass"},
        {"--seed", "K", &seed_s, "seed of the random command programs (same seed, same table)"},
        {"--world", "W", &world, "pool (default) | bay | sea | terrain:FILE"},
        {"--dt", "S", &dt_s,
         "also run a second pass at this step (the first is at the largest step the "
         "world allows, the thesis's 0.1 s)"},
        {"--workers", "N", &workers_s, "fleet threads besides the caller (default: the cores)"},
        {"--vehicle", "F", &vehicle, "vehicle file (default: the built-in NPS AUV II)"},
    };
    const char *usage = "auvsim stress --vehicles N --seconds S --seed K [--world W] [--dt S]";
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, usage, flags, (int)(sizeof flags / sizeof flags[0]), pos,
                       0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (!vehicles || !seconds || !seed_s) {
        fprintf(stderr, "auvsim stress: --vehicles, --seconds and --seed are required\n");
        cli_print_usage(stderr, usage, flags, (int)(sizeof flags / sizeof flags[0]));
        return CLI_USAGE;
    }
    long nveh, seed, workers = -1;
    double secs, dt2 = 0;
    if (cli_int("--vehicles", vehicles, &nveh) || cli_double("--seconds", seconds, &secs) ||
        cli_int("--seed", seed_s, &seed))
        return CLI_USAGE;
    if (workers_s && cli_int("--workers", workers_s, &workers))
        return CLI_USAGE;
    if (nveh < 1 || nveh > 100000 || !(secs > 0)) {
        fprintf(stderr, "auvsim stress: need 1 .. 100000 vehicles and seconds > 0\n");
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
    char msg[600];
    int wrc = wld_open(&w, world ? world : "pool", &v, NULL, msg, sizeof msg);
    if (wrc) {
        fprintf(stderr, "auvsim stress: --world: %s\n", msg);
        return wrc == 2 ? CLI_USAGE : CLI_BAD_INPUT;
    }
    const double dt1 = dyn_env_max_dt(&w.env, DYN_RK4);
    if (dt_s) {
        if (cli_double("--dt", dt_s, &dt2) || !(dt2 > 0) || dt2 > dt1 * (1 + 1e-12)) {
            fprintf(stderr, "auvsim stress: --dt must be in (0, %g] s in this world\n", dt1);
            wld_close(&w);
            return CLI_USAGE;
        }
    }
    double dts[2] = {dt1, dt2};
    const int passes = dt_s ? 2 : 1;
    stress_totals pass[2];
    memset(pass, 0, sizeof pass);
    for (int k = 0; k < passes; k++) {
        if (run_pass(&w, &v, nveh, secs, (uint64_t)seed, dts[k], workers, &pass[k]) != 0) {
            wld_close(&w);
            return CLI_BAD_INPUT;
        }
    }
    wld_close(&w);

    printf("auvsim stress: world %s, %ld vehicles x %g s, seed %ld, rk4, freeboard %.3f m\n",
           w.name, nveh, secs, seed, w.env.freeboard);
    printf("%-5s %-8s %14s %12s %9s %16s  %s\n", "pass", "dt", "vehicle-hours", "steps",
           "wall s", "vehicle-steps/s", "execution");
    long total_viol = 0;
    stress_totals all;
    memset(&all, 0, sizeof all);
    for (int k = 0; k < passes; k++) {
        const stress_totals *p = &pass[k];
        printf("%-5d %-8g %14.3f %12ld %9.2f %16.0f  %s, %d thread%s\n", k + 1, dts[k],
               p->vehicle_s / 3600, p->steps, p->wall_s, p->wall_s > 0 ? p->steps / p->wall_s : 0,
               p->mode, p->threads, p->threads == 1 ? "" : "s");
        for (int m = 0; m < DYN_MAT_COUNT; m++)
            all.contacts[m] += p->contacts[m];
        for (int q = 0; q < V_COUNT; q++) {
            all.v[q].count += p->v[q].count;
            all.v[q].vehicles += p->v[q].vehicles;
            if (p->v[q].worst > all.v[q].worst)
                all.v[q].worst = p->v[q].worst;
        }
        all.vehicle_s += p->vehicle_s;
        all.clipped += p->clipped;
        all.digest = all.digest * 1099511628211ULL ^ p->digest;
    }
    if (dts[0] == 0.1)
        printf("(the first pass's step is both the largest this world allows and the thesis's "
               "0.1 s)\n");
    printf("vehicle-hours simulated: %.3f\n", all.vehicle_s / 3600);
    printf("contacts by material:");
    for (int m = 0; m < DYN_MAT_COUNT; m++)
        printf(" %s %ld%s", dyn_material_name((dyn_material)m), all.contacts[m],
               m + 1 < DYN_MAT_COUNT ? "," : "\n");
    printf("clipped commands: %ld\n", all.clipped);
    printf("%-22s %10s %9s %10s  %s\n", "violation", "samples", "vehicles", "worst", "tolerance");
    const char *tol[V_COUNT] = {"0.25 m (silt 0.5 m)", "0.25 m", "freeboard + 0.05 m",
                                "none", "5 % of kinetic + 50 J (coasting)"};
    for (int q = 0; q < V_COUNT; q++) {
        printf("%-22s %10ld %9ld %10.4f  %s\n", viol_names[q], all.v[q].count,
               all.v[q].vehicles, all.v[q].worst, tol[q]);
        total_viol += all.v[q].count;
    }
    printf("state digest: %016llx\n", (unsigned long long)all.digest);
    printf("command: auvsim stress --vehicles %ld --seconds %g --seed %ld --world %s%s%s\n", nveh,
           secs, seed, w.name, dt_s ? " --dt " : "", dt_s ? dt_s : "");
    printf("result: %s (%ld violating samples)\n", total_viol ? "FAIL" : "PASS", total_viol);
    return total_viol ? CLI_BAD_INPUT : CLI_OK;
}
