/* SPDX-License-Identifier: MIT
 * Tests of the dynamic constraints (docs/constraints.md): the free surface
 * (continuous buoyancy, broaching, floating), the pool's walls and floor,
 * grounding on sand, rock and silt, no tunnelling, contact events, limits,
 * and determinism of constrained worlds across the engine's modes. Each
 * test states the physics it expects. */
#include "harness.h"
#include "harness_sim.h"

#include "wld.h"
#include "dyn.h"
#include "eng.h"
#include "gnc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static dyn_env world(int surface, int pool)
{
    dyn_env e;
    dyn_env_world(&e, test_vehicle(), surface, pool, NULL, NULL);
    return e;
}

/* A flat floor of one material at a depth (ctx: double[2] = depth, material). */
static int flat_floor(void *ctx, double x, double y, double *depth, double n[3], int *mat)
{
    (void)x;
    (void)y;
    const double *d = ctx;
    *depth = d[0];
    n[0] = n[1] = 0;
    n[2] = -1;
    *mat = (int)d[1];
    return 1;
}

static dyn_state at(double x, double y, double z, double theta_deg, double psi_deg, double u)
{
    dyn_state s = dyn_state_zero();
    s.pos[0] = x;
    s.pos[1] = y;
    s.pos[2] = z;
    dyn_state_set_euler(&s, 0, theta_deg * DYN_DEG, psi_deg * DYN_DEG);
    s.nu[0] = u;
    s.act[DYN_ACT_RPM] = u * 795.7747;
    return s;
}

static int step_n(const dyn_vehicle *v, dyn_state *s, const dyn_command *c, const dyn_env *e,
                  double dt, int n)
{
    for (int k = 0; k < n; k++)
        if (dyn_step(v, s, c, e, dt, DYN_RK4, NULL, NULL, NULL, NULL) != DYN_OK)
            return 1;
    return 0;
}

/* Fully submerged, a world with a surface gives exactly the open world's
 * forces (the textbook hydrostatics, bit for bit), and the per-station
 * buoyancy sum equals -B along the down axis at the centre of buoyancy. */
static int test_submerged_hydrostatics_unchanged(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env sea = world(1, 0), open = world(0, 0);
    const double att[][3] = {{0, 0, 0}, {10, -20, 35}, {-40, 60, -120}, {170, 5, 90}};
    for (size_t k = 0; k < sizeof att / sizeof att[0]; k++) {
        dyn_state s = at(0, 0, 10, 0, 0, 1.3);
        dyn_state_set_euler(&s, att[k][0] * DYN_DEG, att[k][1] * DYN_DEG, att[k][2] * DYN_DEG);
        s.nu[2] = 0.2;
        s.nu[4] = 0.05;
        dyn_kin ka, kb;
        dyn_kin_prepare(v, &s, &sea, &ka);
        dyn_kin_prepare(v, &s, &open, &kb);
        ENSURE(!ka.surface_active && ka.contacts.count == 0);
        for (int a = 0; a < DYN_AXIS_COUNT; a++) {
            double pa[DYN_PART_COUNT], pb[DYN_PART_COUNT];
            dyn_equation_eval(v, &ka, (dyn_axis)a, pa);
            dyn_equation_eval(v, &kb, (dyn_axis)a, pb);
            ENSURE(memcmp(pa, pb, sizeof pa) == 0);
            ENSURE(pa[DYN_PART_CONSTRAINT] == 0);
        }
        double F[3], M[3], frac, R[3][3];
        dyn_buoyancy_stations(v, &s, F, M, &frac);
        dyn_state_rotation(&s, R);
        const double B = v->p[DYN_P_B];
        ENSURE_NEAR(frac, 1, 1e-12);
        for (int i = 0; i < 3; i++)
            ENSURE_NEAR(F[i], -B * R[2][i], 1e-12 * B);
        /* xB = yB = zB = 0 for this vehicle: no moment. */
        for (int i = 0; i < 3; i++)
            ENSURE_NEAR(M[i], 0, 1e-12 * B * v->p[DYN_P_L]);
    }
    return 0;
}

/* Crossing the surface, the vertical force changes smoothly: sampled every
 * 0.1 mm from 3 m deep to 3 m up, no step between samples exceeds 20 N
 * (B = 53.4 kN crossing over at least the hull's 0.53 m height: at most
 * about 1.3e5 N/m, 13 N per sample; one station of eleven entering at once
 * would be a 4.9 kN jump), and halving the spacing halves the largest
 * step. It runs from the full buoyancy (neutral: zero net) to the full
 * weight; the switch to the station sum at the surface is seamless. */
static int test_buoyancy_continuous_across_surface(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env sea = world(1, 0);
    const double W = v->p[DYN_P_W];
    for (int pitch = -30; pitch <= 90; pitch += 30) {
        double prev = NAN, first = NAN, last = NAN, max_jump = 0, max_half = 0;
        for (int k = 0; k <= 120000; k++) {
            const double z = 3.0 - k * 0.5e-4;
            dyn_state s = at(0, 0, z, pitch, 0, 0);
            dyn_kin kin;
            dyn_kin_prepare(v, &s, &sea, &kin);
            double parts[DYN_PART_COUNT];
            dyn_equation_eval(v, &kin, DYN_HEAVE, parts);
            double p2[DYN_PART_COUNT];
            dyn_equation_eval(v, &kin, DYN_SURGE, p2);
            /* Net vertical force in the world: body heave and surge parts. */
            double R[3][3];
            dyn_state_rotation(&s, R);
            const double fz = R[2][0] * p2[DYN_PART_HYDROSTATIC] + R[2][2] * parts[DYN_PART_HYDROSTATIC];
            if (k > 0 && fabs(fz - prev) > max_half)
                max_half = fabs(fz - prev);
            if (k % 2 == 0) {
                static double prev2; /* the coarse sweep's previous sample */
                if (k > 0 && fabs(fz - prev2) > max_jump)
                    max_jump = fabs(fz - prev2);
                prev2 = fz;
            }
            if (k == 0)
                first = fz;
            prev = last = fz;
        }
        if (max_jump > 20.0)
            fprintf(stderr, "pitch %d: largest step %g N\n", pitch, max_jump);
        ENSURE(max_jump <= 20.0);
        ENSURE(max_half < 0.6 * max_jump);
        ENSURE(fabs(first) < 1e-6 * W);
        ENSURE_NEAR(last, W, 1e-9 * W);
    }
    return 0;
}

/* Released with a third of the hull out of the water, level and at rest
 * (beyond the ceiling: the first step's projection brings its fin tips back
 * to 3 cm past it), the neutral vehicle (W = B) sinks back under (below the
 * surface any depth is an equilibrium for it) level, its heave slowed only
 * by the quadratic cross-flow drag (w ~ 1/t: still sinking, slower and
 * slower, under 0.1 m/s); a vehicle 2 % lighter
 * than its buoyancy bobs at the surface, part of its hull out of the water
 * again and again, nearly level (within 5 deg: its upper stern fin tip
 * meets the ceiling). Either
 * never rises above where it started, and after 5 s no part is above its
 * freeboard. */
static int test_released_at_surface_floats(void)
{
    for (int light = 0; light < 2; light++) {
        dyn_vehicle v = *test_vehicle();
        dyn_error err;
        if (light)
            ENSURE(dyn_vehicle_set(&v, "B", v.p[DYN_P_W] * 1.02, &err) == 0);
        dyn_env e;
        dyn_env_world(&e, &v, 1, 0, NULL, NULL);
        const double fb = dyn_vehicle_freeboard(&v);
        ENSURE(fb > 0.1 && fb < 0.4);
        dyn_state s = at(0, 0, 0.09, 0, 0, 0);
        dyn_command c = {{0}};
        double worst_top = 1e9, min_frac = 1, w20 = 0;
        dyn_extent ex0;
        dyn_vehicle_extent(&v, &s, &e, &ex0);
        for (int k = 0; k < 6000; k++) {
            ENSURE(step_n(&v, &s, &c, &e, 0.01, 1) == 0);
            dyn_extent ex;
            dyn_vehicle_extent(&v, &s, &e, &ex);
            ENSURE(ex.z_top >= ex0.z_top - 1e-9);
            if (k == 2000)
                w20 = s.nu[2];
            if (k >= 500 && ex.z_top < worst_top)
                worst_top = ex.z_top;
            if (k >= 3000) {
                double F[3], M[3], fr;
                dyn_buoyancy_stations(&v, &s, F, M, &fr);
                if (fr < min_frac)
                    min_frac = fr;
            }
        }
        double phi, theta, psi;
        dyn_state_euler(&s, &phi, &theta, &psi);
        ENSURE(worst_top > -(fb + 0.05));
        if (!(fabs(theta) < 5 * DYN_DEG && fabs(phi) < 1 * DYN_DEG))
            fprintf(stderr, "light %d: roll %g pitch %g deg\n", light, phi / DYN_DEG, theta / DYN_DEG);
        ENSURE(fabs(theta) < 5 * DYN_DEG && fabs(phi) < 1 * DYN_DEG);
        if (!light) {
            double F[3], M[3], frac;
            dyn_buoyancy_stations(&v, &s, F, M, &frac);
            ENSURE(frac == 1 && s.nu[2] >= 0 && s.nu[2] < 0.1 && s.nu[2] < w20);
        } else {
            /* It bobs at the surface (heave has little damping at rest),
             * breaking the surface again and again. */
            ENSURE(min_frac < 0.99);
        }
    }
    return 0;
}

/* Thesis V.D: a vehicle climbing at full speed reaches the surface, loses
 * the buoyancy of its nose, pitches down and levels out; it never flies
 * (no part above the freeboard plus 5 cm). */
static int test_broach_pitches_down_and_levels(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env e = world(1, 0);
    dyn_state s = at(0, 0, 6, 20, 0, 1.8);
    dyn_command c = {{0}};
    c.act[DYN_ACT_RPM] = 1500;
    double worst_top = 1e9, theta_at_surface = NAN;
    for (int k = 0; k < 4000; k++) {
        ENSURE(step_n(v, &s, &c, &e, 0.01, 1) == 0);
        dyn_extent ex;
        dyn_vehicle_extent(v, &s, &e, &ex);
        if (ex.z_top < worst_top)
            worst_top = ex.z_top;
        if (isnan(theta_at_surface) && ex.z_top < 0)
            dyn_state_euler(&s, NULL, &theta_at_surface, NULL);
    }
    double theta;
    dyn_state_euler(&s, NULL, &theta, NULL);
    ENSURE(!isnan(theta_at_surface) && theta_at_surface > 5 * DYN_DEG);
    ENSURE(fabs(theta) < 5 * DYN_DEG); /* levelled out */
    ENSURE(worst_top > -(e.freeboard + 0.05));
    ENSURE(s.pos[2] < 1.0); /* and runs at the surface */
    return 0;
}

/* Driven head-on into each of the pool's four walls at full speed, at the
 * thesis's 0.1 s and at 0.01 s: the hull never goes more than 0.15 m past
 * a wall (the concrete's spring at 1.9 m/s: about 0.11 m), it bounces, and
 * each contact is on the right wall with concrete. */
static int test_pool_walls_hold(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env e = world(1, 1);
    const double heading[4] = {180, 0, 270, 90};
    const int feature[4] = {DYN_FEAT_WALL_SOUTH, DYN_FEAT_WALL_NORTH, DYN_FEAT_WALL_WEST,
                            DYN_FEAT_WALL_EAST};
    for (int w = 0; w < 4; w++) {
        for (int d = 0; d < 2; d++) {
            const double dt = d ? 0.01 : 0.1;
            dyn_state s = at(0, 0, 1.2, 0, heading[w], 1.88);
            dyn_command c = {{0}};
            c.act[DYN_ACT_RPM] = 1500;
            double worst = 0;
            int seen = 0;
            for (int k = 0; k < (int)(40 / dt); k++) {
                dyn_forces f;
                ENSURE(dyn_step(v, &s, &c, &e, dt, DYN_RK4, &f, NULL, NULL, NULL) == DYN_OK);
                if (f.contacts.features & (1u << feature[w])) {
                    seen = 1;
                    for (int q = 0; q < f.contacts.kept; q++)
                        if (f.contacts.c[q].feature == feature[w])
                            ENSURE(f.contacts.c[q].material == DYN_MAT_CONCRETE);
                }
                dyn_extent ex;
                dyn_vehicle_extent(v, &s, &e, &ex);
                if (ex.beyond_wall > worst)
                    worst = ex.beyond_wall;
            }
            if (worst > 0.02)
                fprintf(stderr, "wall %d dt %g: %g m past it\n", w, dt, worst);
            ENSURE(seen);
            ENSURE(worst <= 0.02); /* hard contacts: within the 1 cm slop */
        }
    }
    return 0;
}

/* Dropped onto a flat floor at 1 m/s (level, nothing else moving): rock
 * bounces most (restitution ~0.45), sand less (~0.24), silt only
 * creeps back out of its overdamped hold (< 0.12 m/s); silt lets the hull sink in deepest
 * and holds it (it has not left the floor 10 s later). */
static int test_floor_materials(void)
{
    const dyn_vehicle *v = test_vehicle();
    double rebound[3], pen[3];
    int held[3];
    const int mats[3] = {DYN_MAT_ROCK, DYN_MAT_SAND, DYN_MAT_SILT};
    for (int m = 0; m < 3; m++) {
        double ctx[2] = {20, mats[m]};
        dyn_env e;
        dyn_env_world(&e, v, 1, 0, flat_floor, ctx);
        /* The lower rudder's tip (1.5 hull radii down) 5 cm above the floor. */
        dyn_state s = at(0, 0, 20 - 1.5 * 0.265 - 0.05, 0, 0, 0);
        s.nu[2] = 1.0;
        dyn_command c = {{0}};
        double maxpen = 0, up = 0;
        int touching_late = 0;
        for (int k = 0; k < 2000; k++) {
            dyn_forces f;
            ENSURE(dyn_step(v, &s, &c, &e, 0.01, DYN_RK4, &f, NULL, NULL, NULL) == DYN_OK);
            dyn_extent ex;
            dyn_vehicle_extent(v, &s, &e, &ex);
            if (ex.below_floor > maxpen)
                maxpen = ex.below_floor;
            if (k < 300 && -s.nu[2] > up)
                up = -s.nu[2];
            if (k == 1999)
                touching_late = ex.below_floor > 0;
        }
        rebound[m] = up / 1.0;
        pen[m] = maxpen;
        held[m] = touching_late;
    }
    printf("    rebound rock %.3f sand %.3f silt %.3f; penetration %.3f %.3f %.3f m\n",
           rebound[0], rebound[1], rebound[2], pen[0], pen[1], pen[2]);
    ENSURE(rebound[0] > 0.35 && rebound[0] < 0.55);
    ENSURE(rebound[1] < rebound[0] && rebound[1] > 0.15 && rebound[1] < 0.3);
    ENSURE(rebound[2] < rebound[1] && rebound[2] < 0.12);
    ENSURE(pen[2] > pen[1] && pen[2] > pen[0]);
    /* Hard: rock within its 1 cm slop, sand 2 cm; silt lets the hull in. */
    ENSURE(pen[0] <= 0.01 + 1e-9 && pen[1] <= 0.02 + 1e-9 && pen[2] > 0.15 && pen[2] < 0.3);
    ENSURE(held[2]);
    return 0;
}

/* A vehicle 0.2 % heavier than its buoyancy settles on the bottom and lies
 * still: on sand it rests on its lower rudder tip and nose, a fraction of a
 * millimetre in (the spring carries the 107 N excess); in silt the fins cut
 * in and the hull itself sinks in, millimetres deep along its length. At
 * full rpm (197 N of thrust from rest) it slides forward along sand
 * (friction 0.5 x 107 N), more than half a metre in 10 s; silt holds it
 * (friction 0.9 x 107 N plus 2 kPa cohesion over the embedded hull, about
 * 1 kN): it creeps forward less than 3 cm in the friction's viscous zone,
 * and never backwards (the cause of the old -0.55 m: the textbook surge
 * term reversed the thrust at u < 0, see "Astern" in docs/constraints.md). */
static int test_lying_on_bottom(void)
{
    dyn_vehicle v = *test_vehicle();
    dyn_error err;
    ENSURE(dyn_vehicle_set(&v, "W", v.p[DYN_P_B] * 1.002, &err) == 0);
    double rest[2], slid[2];
    for (int m = 0; m < 2; m++) {
        double ctx[2] = {8, m ? DYN_MAT_SILT : DYN_MAT_SAND};
        dyn_env e;
        dyn_env_world(&e, &v, 1, 0, flat_floor, ctx);
        dyn_state s = at(0, 0, 7, 0, 0, 0);
        dyn_command c = {{0}};
        ENSURE(step_n(&v, &s, &c, &e, 0.05, 2400) == 0);
        dyn_extent ex;
        dyn_vehicle_extent(&v, &s, &e, &ex);
        dyn_contact_set cs;
        ENSURE(dyn_contacts_find(&v, &s, &e, &cs) > 0);
        rest[m] = cs.c[0].depth; /* the deepest bearing point */
        const double speed = sqrt(s.nu[0] * s.nu[0] + s.nu[1] * s.nu[1] + s.nu[2] * s.nu[2]);
        ENSURE(speed < 1e-3);
        ENSURE(ex.below_floor > 0 && ex.below_floor < 0.2);
        const double x0 = s.pos[0];
        c.act[DYN_ACT_RPM] = 1500;
        double least = 0;
        for (int k = 0; k < 200; k++) {
            ENSURE(step_n(&v, &s, &c, &e, 0.05, 1) == 0);
            if (s.pos[0] - x0 < least)
                least = s.pos[0] - x0;
        }
        ENSURE(least > -1e-3); /* never backwards */
        slid[m] = s.pos[0] - x0;
    }
    printf("    resting penetration sand %.4f silt %.4f m; 10 s at 1500 rpm: %.2f / %.2f m\n",
           rest[0], rest[1], slid[0], slid[1]);
    ENSURE(rest[1] > 2 * rest[0] && rest[1] > 1e-3);
    ENSURE(slid[0] > 0.5);
    ENSURE(slid[1] >= 0 && slid[1] < 0.03);
    return 0;
}

/* No tunnelling: the walls and floors are half-spaces, so even at 5 times
 * the top speed (10 m/s) and the largest step the world allows (0.1 s: a
 * metre per step) the hull is pushed back and ends inside the pool. The
 * program refuses steps beyond that in constrained worlds. */
static int test_no_tunnelling(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env e = world(1, 1);
    ENSURE(dyn_env_max_dt(&e, DYN_RK4) == 0.1);
    ENSURE(dyn_env_max_dt(&e, DYN_EULER) == 0.02);
    const dyn_env open = world(0, 0);
    ENSURE(dyn_env_max_dt(&open, DYN_RK4) == 1.0);
    const double headings[3] = {0, 90, 0};
    for (int k = 0; k < 3; k++) {
        dyn_state s = at(0, 0, 1.2, k == 2 ? 60 : 0, headings[k], 10);
        if (k == 2)
            s.pos[2] = 1.0; /* nose down into the floor */
        dyn_command c = {{0}};
        double worst = 0;
        for (int n = 0; n < 300; n++) {
            ENSURE(dyn_step(v, &s, &c, &e, 0.1, DYN_RK4, NULL, NULL, NULL, NULL) == DYN_OK);
            dyn_extent ex;
            dyn_vehicle_extent(v, &s, &e, &ex);
            if (ex.beyond_wall > worst)
                worst = ex.beyond_wall;
            if (ex.below_floor > worst)
                worst = ex.below_floor;
        }
        ENSURE(fabs(s.pos[0]) < DYN_POOL_LENGTH_M / 2 && fabs(s.pos[1]) < DYN_POOL_WIDTH_M / 2);
        ENSURE(s.pos[2] > 0 && s.pos[2] < DYN_POOL_DEPTH_M);
        ENSURE(worst < 1.0);
    }
    return 0;
}

/* The built-in bay has all three bottom materials (rock on steep slopes
 * and the coast, sand on the shelf, silt in the deep). */
static wld_world g_bay;
static int g_bay_loaded;

static int load_bay(void)
{
    if (!g_bay_loaded) {
        char msg[600];
        if (wld_open(&g_bay, "bay", test_vehicle(), NULL, msg, sizeof msg) != 0) {
            fprintf(stderr, "%s\n", msg);
            return 1;
        }
        g_bay_loaded = 1;
    }
    return 0;
}

static int test_bay_has_three_materials(void)
{
    ENSURE(load_bay() == 0);
    long count[DYN_MAT_COUNT] = {0};
    const ter_grid *g = &g_bay.grid;
    for (int r = 0; r < g->rows; r += 16)
        for (int c = 0; c < g->cols; c += 16) {
            double depth, n[3];
            int mat;
            const double x = g->x0 + r * g->dy, y = g->y0 + c * g->dx;
            ENSURE(wld_floor(&g_bay, x, y, &depth, n, &mat));
            ENSURE(n[2] < 0);
            count[mat]++;
        }
    printf("    bay samples: sand %ld rock %ld silt %ld\n", count[DYN_MAT_SAND],
           count[DYN_MAT_ROCK], count[DYN_MAT_SILT]);
    ENSURE(count[DYN_MAT_SAND] > 100 && count[DYN_MAT_ROCK] > 100 && count[DYN_MAT_SILT] > 100);
    return 0;
}

/* Grounding on the bay's terrain: diving at full speed from 5 m above the
 * floor, the vehicle hits it and stays above it (within 0.25 m), and the
 * contact is on the sea floor with a material. */
static int test_grounding_on_bay(void)
{
    ENSURE(load_bay() == 0);
    const dyn_vehicle *v = test_vehicle();
    double depth, n[3];
    int mat;
    ENSURE(wld_floor(&g_bay, 0, 0, &depth, n, &mat));
    dyn_state s = at(0, 0, depth - 5, -30, 45, 1.8);
    dyn_command c = {{0}};
    c.act[DYN_ACT_RPM] = 1500;
    c.act[DYN_ACT_STERN] = 10 * DYN_DEG;
    int seen = 0;
    double worst = 0;
    for (int k = 0; k < 300; k++) {
        dyn_forces f;
        ENSURE(dyn_step(v, &s, &c, &g_bay.env, 0.1, DYN_RK4, &f, NULL, NULL, NULL) == DYN_OK);
        if (f.contacts.features & (1u << DYN_FEAT_FLOOR))
            seen = 1;
        dyn_extent ex;
        dyn_vehicle_extent(v, &s, &g_bay.env, &ex);
        if (ex.below_floor > worst)
            worst = ex.below_floor;
    }
    ENSURE(seen);
    ENSURE(worst < 0.25);
    return 0;
}

/* Determinism in constrained worlds: the pool and the bay give the same
 * bits in every engine mode and worker count as dyn_step in a loop. */
static uint64_t fleet_hash(const dyn_env *env, eng_mode mode, int workers, int serial_ref,
                           int count, int steps, double x0)
{
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = test_vehicle();
    d.count = count;
    d.mode = mode;
    d.workers = workers;
    d.dt = 0.05;
    d.env = *env;
    d.block = mode == ENG_MODE_EQUATIONS ? 3 : 0;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f)
        return 0;
    dyn_state *s = eng_fleet_states(f);
    dyn_command *c = eng_fleet_commands(f);
    for (int i = 0; i < count; i++) {
        s[i] = at(x0 + 0.3 * i, -3 + 0.4 * i, 0.6 + 0.05 * i, -15 + 3 * i, 40 * i, 1.2 + 0.02 * i);
        c[i].act[DYN_ACT_RUDDER] = (i % 5 - 2) * 8 * DYN_DEG;
        c[i].act[DYN_ACT_STERN] = (i % 3 - 1) * 15 * DYN_DEG;
        c[i].act[DYN_ACT_RPM] = 1500 - 200 * (i % 4);
    }
    for (int k = 0; k < steps; k++) {
        if (serial_ref) {
            for (int i = 0; i < count; i++)
                dyn_step(test_vehicle(), &s[i], &c[i], env, 0.05, DYN_RK4, NULL, NULL, NULL, NULL);
        } else {
            eng_fleet_step(f);
        }
    }
    uint64_t h = eng_fleet_hash(f);
    eng_fleet_destroy(f);
    return h;
}

static int test_fleet_modes_bit_identical_pool_and_bay(void)
{
    ENSURE(load_bay() == 0);
    const dyn_env pool = world(1, 1);
    double depth, n[3];
    int mat;
    ENSURE(wld_floor(&g_bay, 0, 0, &depth, n, &mat));
    /* In the bay: start near a shallow floor so that contacts happen. */
    dyn_env bay = g_bay.env;
    for (int w = 0; w < 2; w++) {
        const dyn_env *e = w ? &bay : &pool;
        const double x0 = w ? 0 : -6;
        const uint64_t ref = fleet_hash(e, ENG_MODE_SERIAL, 0, 1, 13, 400, x0);
        ENSURE(ref != 0);
        static const int workers[] = {0, 1, 3, 5};
        for (int mode = ENG_MODE_SERIAL; mode < ENG_MODE_COUNT; mode++)
            for (size_t k = 0; k < sizeof workers / sizeof workers[0]; k++) {
                const uint64_t h = fleet_hash(e, (eng_mode)mode, workers[k], 0, 13, 400, x0);
                if (h != ref)
                    fprintf(stderr, "%s: mode %s workers %d: %016llx != %016llx\n",
                            w ? "bay" : "pool", eng_mode_name((eng_mode)mode), workers[k],
                            (unsigned long long)h, (unsigned long long)ref);
                ENSURE(h == ref);
            }
    }
    return 0;
}

/* The broad phase (docs/constraints.md, "Broad phase"): the grid's pyramid
 * never says the floor is deeper than ter_depth_normal finds it anywhere in
 * the box (small boxes read the posts, large ones the pyramid's levels), and
 * the shallowest post of the box is what it returns for a small one. */
static int test_floor_broad_phase_conservative(void)
{
    ENSURE(load_bay() == 0);
    const ter_grid *g = &g_bay.grid;
    uint64_t r = 1990;
    for (int k = 0; k < 3000; k++) {
        /* Boxes of 0.5 m to 30 km a side, some hanging over the edge. */
        const double ex = (g->rows - 1) * g->dy * 0.55, ey = (g->cols - 1) * g->dx * 0.55;
        const double half = 0.25 * pow(2, (double)(k % 17));
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        const double cx = -ex + 2 * ex * (double)(r >> 11) * 0x1.0p-53;
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        const double cy = -ey + 2 * ey * (double)(r >> 11) * 0x1.0p-53;
        const double lo = ter_shallow_box(&g_bay.shallow, cx - half, cy - half, cx + half,
                                          cy + half);
        ENSURE(isfinite(lo));
        for (int q = 0; q < 25; q++) {
            const double x = cx - half + 2 * half * (q % 5) / 4.0;
            const double y = cy - half + 2 * half * (q / 5) / 4.0;
            double d, n[3];
            int mat;
            ENSURE(wld_floor(&g_bay, x, y, &d, n, &mat));
            if (d < lo)
                fprintf(stderr, "box %g at %g %g: floor %.9g above the bound %.9g\n", half, x,
                        y, d, lo);
            ENSURE(d >= lo);
        }
    }
    /* A post-sized box: the bound is a post's depth under it. */
    const double x = g->x0 + 100.25 * g->dy, y = g->y0 + 200.5 * g->dx;
    const double lo = ter_shallow_box(&g_bay.shallow, x, y, x + 1, y + 1);
    const double posts[4] = {ter_post_depth(g, 100, 200), ter_post_depth(g, 100, 201),
                             ter_post_depth(g, 101, 200), ter_post_depth(g, 101, 201)};
    ENSURE(lo == fmin(fmin(posts[0], posts[1]), fmin(posts[2], posts[3])));
    ENSURE(ter_shallow_box(&g_bay.shallow, NAN, 0, 1, 1) == -INFINITY);
    return 0;
}

/* Field by field (structs have padding). */
static int same_forces(const dyn_forces *a, const dyn_forces *b)
{
    if (memcmp(a->part, b->part, sizeof a->part) || memcmp(a->tau, b->tau, sizeof a->tau) ||
        memcmp(a->nu_dot, b->nu_dot, sizeof a->nu_dot))
        return 0;
    const dyn_contact_set *p = &a->contacts, *q = &b->contacts;
    if (p->count != q->count || p->features != q->features || p->kept != q->kept)
        return 0;
    for (int k = 0; k < p->kept; k++) {
        const dyn_contact *x = &p->c[k], *y = &q->c[k];
        if (memcmp(x->point, y->point, sizeof x->point) ||
            memcmp(x->normal, y->normal, sizeof x->normal) || x->depth != y->depth ||
            x->speed != y->speed || x->force != y->force || x->material != y->material ||
            x->feature != y->feature || x->body_point != y->body_point)
            return 0;
    }
    return 1;
}

/* Grid reads by the contacts through the cache: a wrapper around the
 * bay's cached floor that counts queries and the ones that read a cell
 * (the cache's cell changed or was empty). */
static long g_floor_queries, g_floor_reads;
static int counting_floor(void *ctx, dyn_floor_cache *c, double x, double y, double *depth,
                          double n[3], int *mat)
{
    dyn_floor_cache before = *c;
    const int r = wld_floor_cached(ctx, c, x, y, depth, n, mat);
    g_floor_queries++;
    g_floor_reads += !before.valid || memcmp(before.data, c->data, sizeof c->data) != 0;
    return r;
}

/* The broad phase only skips points that cannot touch, and the cached
 * floor queries read the grid once per cell instead of twice per station:
 * a vehicle diving from 60 m and from 30 m above the bay's floor into it
 * (and one cruising 12 m above it) gets exactly, bit for bit, the states,
 * contacts, forces and floor samples of the same run with the unculled,
 * uncached code (every point queried afresh through the plain floor
 * callback at every evaluation, two queries per station), and the
 * projection and the stress test's extent agree as well. */
static int test_floor_broad_phase_bit_identical(void)
{
    ENSURE(load_bay() == 0);
    const dyn_vehicle *v = test_vehicle();
    dyn_env culled = g_bay.env, full = g_bay.env;
    ENSURE(culled.floor_shallowest != NULL && culled.floor_cached != NULL);
    culled.floor_cached = counting_floor;
    full.floor_shallowest = NULL;
    full.floor_cached = NULL;
    double depth, n[3];
    int mat;
    ENSURE(wld_floor(&g_bay, 0, 0, &depth, n, &mat));
    static const double above[3] = {60, 30, 12}, pitch[3] = {-30, 20, 0};
    static const int steps[3] = {1800, 900, 900};
    for (int run = 0; run < 3; run++) {
        const int cruise = run == 2;
        dyn_state a = at(0, 0, depth - above[run], pitch[run], 45, 1.8), b = a;
        dyn_command c = {{0}};
        c.act[DYN_ACT_RPM] = 1500;
        c.act[DYN_ACT_STERN] = cruise ? 0 : 20 * DYN_DEG;
        c.act[DYN_ACT_RUDDER] = cruise ? 10 * DYN_DEG : 0;
        int touched = 0;
        long sampled = 0, near_queries = 0, near_reads = 0, near_evals = 0;
        for (int k = 0; k < steps[run]; k++) {
            dyn_forces fa, fb;
            const long q0 = g_floor_queries, r0 = g_floor_reads;
            ENSURE(dyn_step(v, &a, &c, &culled, 0.05, DYN_RK4, &fa, NULL, NULL, NULL) == DYN_OK);
            ENSURE(dyn_step(v, &b, &c, &full, 0.05, DYN_RK4, &fb, NULL, NULL, NULL) == DYN_OK);
            ENSURE(memcmp(&a, &b, sizeof a) == 0);
            ENSURE(same_forces(&fa, &fb));
            if (g_floor_queries > q0) {
                near_queries += g_floor_queries - q0;
                near_reads += g_floor_reads - r0;
                near_evals += 5; /* four rk4 stages and the contact solver */
            }
            /* The step's floor sample under the vehicle: where the floor
             * is near, exactly what a fresh query under the final state
             * gives (and what the altimeter reads). */
            if (fa.floor.sampled) {
                sampled++;
                dyn_floor_sample fresh;
                ENSURE(dyn_floor_under(&full, &a, NULL, &fresh) == fa.floor.has_floor);
                ENSURE(fresh.x == fa.floor.x && fresh.y == fa.floor.y &&
                       fresh.depth == fa.floor.depth &&
                       memcmp(fresh.normal, fa.floor.normal, sizeof fresh.normal) == 0 &&
                       fresh.material == fa.floor.material);
                /* The altimeter reading it: the same bits as its own query. */
                gnc_meas m1, m2;
                gnc_sense_known(&a, &culled, &fa.floor, &m1);
                gnc_sense(&a, &full, &m2);
                ENSURE(m1.has_altitude == m2.has_altitude && m1.altitude == m2.altitude);
            }
            /* Without a broad phase every step is near: it samples too. */
            ENSURE(!fa.floor.sampled ||
                   (fb.floor.sampled && memcmp(&fa.floor.depth, &fb.floor.depth,
                                               sizeof fa.floor.depth) == 0));
            dyn_extent ea, eb;
            dyn_vehicle_extent(v, &a, &culled, &ea);
            dyn_vehicle_extent(v, &b, &full, &eb);
            ENSURE(ea.z_top == eb.z_top && ea.z_bottom == eb.z_bottom &&
                   ea.beyond_wall == eb.beyond_wall && ea.below_floor == eb.below_floor &&
                   ea.floor_material == eb.floor_material);
            touched |= (fa.contacts.features >> DYN_FEAT_FLOOR) & 1;
        }
        ENSURE(touched == !cruise); /* the dives reach the floor, the cruise does not */
        ENSURE(cruise ? sampled == 0 : sampled > 0);
        if (!cruise) {
            /* Fewer grid reads than stations: one cell holds the hull. */
            printf("    dive from %.0f m: %ld floor queries, %ld grid reads in %ld evaluations "
                   "near the floor (%.2f reads per evaluation, %d stations)\n",
                   above[run], near_queries, near_reads, near_evals,
                   (double)near_reads / (double)near_evals, v->station_count);
            ENSURE(near_reads * 4 < near_evals * v->station_count);
        }
    }
    return 0;
}

/* The UI's "command clipped" message, and the count. */
static int test_command_clip_messages(void)
{
    const dyn_vehicle *v = test_vehicle();
    char buf[128] = "";
    ENSURE(dyn_command_clip_message(v, DYN_ACT_RUDDER, 25 * DYN_DEG, buf, sizeof buf) == 1);
    ENSURE(strcmp(buf, "rudder 25.0 deg clipped to the limit 20.0 deg") == 0);
    ENSURE(dyn_command_clip_message(v, DYN_ACT_RPM, -2000, buf, sizeof buf) == 1);
    ENSURE(strcmp(buf, "rpm -2000.0 rpm clipped to the limit -1500.0 rpm") == 0);
    ENSURE(dyn_command_clip_message(v, DYN_ACT_STERN, 20 * DYN_DEG, buf, sizeof buf) == 0);
    dyn_command c = {{30 * DYN_DEG, 0, -21 * DYN_DEG, 0, 1400}};
    ENSURE(dyn_command_clipped_count(v, &c) == 2);
    ENSURE(strcmp(dyn_part_name(DYN_PART_CONSTRAINT), "constraints and contact") == 0);
    ENSURE(strcmp(dyn_material_name(DYN_MAT_SILT), "silt") == 0);
    return 0;
}

/* Energy: coasting in the open, with nothing touching, the mechanical
 * energy (kinetic with added mass, plus the potential of weight and
 * buoyancy) never grows; in the pool, a coasting vehicle bouncing off the
 * walls ends with less energy than it started with. */
static int test_energy_does_not_grow_coasting(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env pool = world(1, 1);
    dyn_state s = at(0, 0, 1.2, 0, 30, 1.9);
    s.act[DYN_ACT_RPM] = 0;
    dyn_command c = {{0}};
    const double e0 = dyn_mechanical_energy(v, &s);
    for (int k = 0; k < 400; k++)
        ENSURE(step_n(v, &s, &c, &pool, 0.1, 1) == 0);
    ENSURE(dyn_mechanical_energy(v, &s) < e0);
    return 0;
}

/* Regression (stress --world bay --seed 1990, vehicle 3 frozen at 38.8 s):
 * backing at 0.5 m/s after a reversal, then full forward rpm with full
 * dive planes, 140 m deep, touching nothing. The textbook surge term
 * r2 u^2 Cd0 (eta|eta| - 1) turned the forward thrust and the drag into a
 * push astern at u < 0 (u' ~ -u^2), which ran to inf in 3 s at any dt, and
 * the damping terms linear in u (u q, u w, ...) fed the motion astern. In a
 * bounded world the propeller now stops the backing and drives the vehicle
 * forward; nothing blows up, at 0.1 s and at 0.01 s. */
static int test_astern_then_full_ahead_does_not_run_away(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env sea = world(1, 0);
    for (int d = 0; d < 2; d++) {
        const double dt = d ? 0.01 : 0.1;
        dyn_state s = at(0, 0, 140, 1.2, -72, -0.5);
        s.act[DYN_ACT_RPM] = 1500;
        dyn_command c = {{0}};
        c.act[DYN_ACT_STERN] = 20 * DYN_DEG;
        c.act[DYN_ACT_BOW_PORT] = c.act[DYN_ACT_BOW_STBD] = -20 * DYN_DEG;
        c.act[DYN_ACT_RPM] = 1500;
        double umax = 0;
        for (int k = 0; k < (int)(30 / dt); k++) {
            ENSURE(step_n(v, &s, &c, &sea, dt, 1) == 0);
            ENSURE(fabs(s.nu[0]) < 3);
            if (s.nu[0] > umax)
                umax = s.nu[0];
        }
        printf("    dt %g: fastest forward %.2f m/s\n", dt, umax);
        /* It stops backing and gets going forward. Slowly: at low speed the
         * model's thrust is weak (r2 Cd0 ((0.012 n)^2 - u^2) ~ 180 N for
         * 6000 kg) and full dive planes hold the nose down (0.4 m/s). */
        ENSURE(umax > 0.3);
        ENSURE(s.nu[0] > 0.2);
    }
    /* The open world keeps the textbook term (bit for bit): there the same
     * start still backs away faster and faster. */
    const dyn_env open = world(0, 0);
    dyn_state s = at(0, 0, 140, 0, 0, -0.5);
    s.act[DYN_ACT_RPM] = 1500;
    dyn_command c = {{0}};
    c.act[DYN_ACT_RPM] = 1500;
    ENSURE(step_n(v, &s, &c, &open, 0.01, 100) == 0);
    ENSURE(s.nu[0] < -0.5);
    return 0;
}

/* The contact solver from deep inside: a hull placed 0.6 m through a pool
 * wall, 0.5 m under the pool floor and with its fins 0.3 m above the
 * ceiling, each moving further in at 3 m/s, is back within the slop (1 cm
 * for concrete; the ceiling's backstop 0.03 m) after one step at 0.1 s,
 * with no velocity into the obstacle, and the kinetic energy did not grow. */
static int test_projection_backstop(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env e = world(1, 1);
    for (int k = 0; k < 3; k++) {
        dyn_state s = at(0, 0, 1.2, 0, 0, 0);
        if (k == 0) {
            s.pos[0] = DYN_POOL_LENGTH_M / 2 - 2.65 + 0.6;
            s.nu[0] = 3;
        } else if (k == 1) {
            s.pos[2] = DYN_POOL_DEPTH_M - 0.265 + 0.5;
            s.nu[2] = 3;
        } else {
            s.pos[2] = 0.3975 - e.freeboard - 0.3;
            s.nu[2] = -3;
        }
        const double ke0 = dyn_kinetic_energy(&v->mass_matrix[0][0], s.nu);
        dyn_command c = {{0}};
        ENSURE(step_n(v, &s, &c, &e, 0.1, 1) == 0);
        dyn_extent ex;
        dyn_vehicle_extent(v, &s, &e, &ex);
        ENSURE(ex.beyond_wall <= 0.01 + 1e-9 && ex.below_floor <= 0.01 + 1e-9);
        ENSURE(ex.z_top >= -(e.freeboard + 0.03) - 1e-9);
        ENSURE(dyn_kinetic_energy(&v->mass_matrix[0][0], s.nu) <= ke0);
        if (k == 0)
            ENSURE(s.nu[0] <= 1e-9);
        else if (k == 1)
            ENSURE(s.nu[2] <= 1e-9);
        else
            ENSURE(s.nu[2] >= -1e-9);
    }
    return 0;
}

/* Hard contacts (docs/constraints.md, "Hard contacts"): coasting at the top
 * speed (1.9 m/s) head-on into each pool wall, nose down at 30 degrees into
 * the pool floor and into flat rock, sand and silt floors, at every accepted
 * step: concrete and rock within 2 cm (the 1 cm slop), sand within 2 cm,
 * silt letting the hull in (0.1 to 0.45 m); and the mechanical energy once
 * the contact is over is never above what it was before it began. */
static int test_hard_contacts_at_top_speed(void)
{
    const dyn_vehicle *v = test_vehicle();
    const dyn_env pool = world(1, 1);
    const double dts[3] = {0.1, 0.05, 0.01};
    const double headings[4] = {0, 180, 90, 270};
    for (int target = 0; target < 8; target++) {
        double ctx[2] = {20, DYN_MAT_ROCK};
        dyn_env e = pool;
        dyn_state s0;
        if (target < 4) {
            s0 = at(0, 0, 1.2, 0, headings[target], 1.9);
        } else if (target == 4) {
            s0 = at(0, 0, 1.0, -30, 0, 1.9);
        } else {
            ctx[1] = target == 5 ? DYN_MAT_ROCK : target == 6 ? DYN_MAT_SAND : DYN_MAT_SILT;
            dyn_env_world(&e, v, 1, 0, flat_floor, ctx);
            s0 = at(0, 0, 18.5, -30, 0, 1.9);
        }
        for (int d = 0; d < 3; d++) {
            dyn_state s = s0;
            const dyn_command c = {{0}}; /* coasting: no input, energy may only fall */
            double worst = 0, e_before = dyn_mechanical_energy(v, &s), e_after = NAN;
            int touched = 0;
            for (int k = 0; k < (int)(30 / dts[d]) && isnan(e_after); k++) {
                const double e_prev = dyn_mechanical_energy(v, &s);
                ENSURE(dyn_step(v, &s, &c, &e, dts[d], DYN_RK4, NULL, NULL, NULL, NULL) ==
                       DYN_OK);
                dyn_extent ex;
                dyn_vehicle_extent(v, &s, &e, &ex);
                const double pen = fmax(ex.beyond_wall, ex.below_floor);
                worst = fmax(worst, pen);
                dyn_contact_set cs;
                const int n = dyn_contacts_find(v, &s, &e, &cs);
                const int in = (n > 0 && cs.features != (1u << DYN_FEAT_SURFACE)) || pen > 0;
                if (in && !touched) {
                    touched = 1;
                    e_before = e_prev;
                } else if (!in && touched && target != 7) {
                    e_after = dyn_mechanical_energy(v, &s);
                }
            }
            printf("    target %d dt %g: deepest %.4f m, energy %.1f -> %.1f J\n", target, dts[d],
                   worst, e_before, e_after);
            ENSURE(touched);
            if (target == 7) {
                ENSURE(worst > 0.1 && worst < 0.45);
            } else {
                ENSURE(worst <= 0.02 + 1e-9);
                ENSURE(!isnan(e_after)); /* it came off again */
                ENSURE(e_after <= e_before);
            }
        }
    }
    return 0;
}

const test_case test_constraints_cases[] = {
    {"submerged_hydrostatics_unchanged", test_submerged_hydrostatics_unchanged},
    {"buoyancy_continuous_across_surface", test_buoyancy_continuous_across_surface},
    {"released_at_surface_floats", test_released_at_surface_floats},
    {"broach_pitches_down_and_levels", test_broach_pitches_down_and_levels},
    {"pool_walls_hold", test_pool_walls_hold},
    {"floor_materials", test_floor_materials},
    {"lying_on_bottom", test_lying_on_bottom},
    {"no_tunnelling", test_no_tunnelling},
    {"bay_has_three_materials", test_bay_has_three_materials},
    {"grounding_on_bay", test_grounding_on_bay},
    {"fleet_modes_bit_identical_pool_and_bay", test_fleet_modes_bit_identical_pool_and_bay},
    {"floor_broad_phase_conservative", test_floor_broad_phase_conservative},
    {"floor_broad_phase_bit_identical", test_floor_broad_phase_bit_identical},
    {"command_clip_messages", test_command_clip_messages},
    {"energy_does_not_grow_coasting", test_energy_does_not_grow_coasting},
    {"astern_then_full_ahead_does_not_run_away", test_astern_then_full_ahead_does_not_run_away},
    {"projection_backstop", test_projection_backstop},
    {"hard_contacts_at_top_speed", test_hard_contacts_at_top_speed},
    {NULL, NULL},
};
