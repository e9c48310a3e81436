/* SPDX-License-Identifier: MIT
 * The shared set-ups of harness_sim.h. */
#include "harness_sim.h"
#include "harness.h"

#include <stdlib.h>
#include <string.h>

const dyn_vehicle *test_vehicle(void)
{
    static dyn_vehicle v;
    static int loaded;
    if (!loaded) {
        dyn_error err;
        if (dyn_vehicle_load_or_default(NULL, &v, &err) != 0) {
            fprintf(stderr, "cannot load the default vehicle: %s\n", err.msg);
            exit(1);
        }
        loaded = 1;
    }
    return &v;
}

int test_mesh_alloc(ter_mesh *m, const ter_vtra_params *p)
{
    memset(m, 0, sizeof *m);
    size_t nv, nt, nb;
    if (ter_vtra_capacity(p, &nv, &nt, &nb) != TER_OK)
        return 1;
    m->verts = malloc(nv * sizeof *m->verts);
    m->index = malloc(3 * nt * sizeof *m->index);
    m->blocks = malloc(nb * sizeof *m->blocks);
    m->vert_cap = nv;
    m->tri_cap = nt;
    m->block_cap = nb;
    if (!m->verts || !m->index || !m->blocks) {
        test_mesh_free(m);
        return 1;
    }
    return 0;
}

void test_mesh_free(ter_mesh *m)
{
    free(m->verts);
    free(m->index);
    free(m->blocks);
    memset(m, 0, sizeof *m);
}

int test_same_mesh(const ter_mesh *a, const ter_mesh *b)
{
    ENSURE(a->vert_count == b->vert_count && a->tri_count == b->tri_count &&
           a->block_count == b->block_count);
    ENSURE(memcmp(a->index, b->index, 12 * a->tri_count) == 0);
    for (size_t i = 0; i < a->vert_count; i++) {
        const ter_vertex *u = a->verts + i, *v = b->verts + i;
        ENSURE(u->row == v->row && u->col == v->col && u->level == v->level);
        ENSURE(u->z0 == v->z0 && u->z1 == v->z1 && u->nx == v->nx && u->ny == v->ny);
        ENSURE(u->z == v->z && u->morph == v->morph);
        ENSURE_NEAR(a->origin_x + u->x, b->origin_x + v->x, 0.02);
        ENSURE_NEAR(a->origin_y + u->y, b->origin_y + v->y, 0.02);
    }
    for (size_t i = 0; i < a->block_count; i++) {
        const ter_block *p = a->blocks + i, *q = b->blocks + i;
        ENSURE(p->first_tri == q->first_tri && p->tri_count == q->tri_count);
        if (p->tri_count)
            ENSURE(p->rmin == q->rmin && p->rmax == q->rmax && p->cmin == q->cmin &&
                   p->cmax == q->cmax && p->zmin == q->zmin && p->zmax == q->zmax);
    }
    return 0;
}

eng_fleet *test_mission_fleet(gnc_pilot *p, const gnc_mission *m, const dyn_vehicle *v,
                              const dyn_env *env)
{
    gnc_error ge;
    if (gnc_pilot_init(p, m, v, env, 0.01, 10, -1, &ge) != 0) {
        fprintf(stderr, "gnc_pilot_init: %s\n", ge.msg);
        return NULL;
    }
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.count = 1;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.dt = 0.01;
    d.env = *env;
    d.control = gnc_fleet_control;
    d.control_ctx = p;
    eng_error ee;
    eng_fleet *f = eng_fleet_create(&d, &ee);
    if (!f) {
        fprintf(stderr, "eng_fleet_create: %s\n", ee.msg);
        gnc_pilot_free(p);
        return NULL;
    }
    eng_fleet_states(f)[0] = m->start;
    eng_fleet_commands(f)[0] = m->start_cmd;
    return f;
}
