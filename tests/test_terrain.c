/* SPDX-License-Identifier: MIT
 * Terrain tests: formula counts, mesh topology (no cracks, no T-junctions,
 * no overlap), lattice anchoring, morph continuity, incremental update ==
 * full build, culling, queries, loaders and hygiene (on shared/data when
 * present), the bay world, auto-resolution and paging. */
#include "harness.h"
#include "harness_sim.h"
#include "ter.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ------------------------------------------------------------- helpers */

/* A smooth, non-trivial synthetic grid (hills + ridges). */
static int synth(ter_grid *g, int n, double sp)
{
    if (ter_grid_create(g, n, n, sp, sp) != TER_OK)
        return 1;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            g->elev[(long)r * n + c] =
                (float)(-500 + 120 * sin(r * 0.021) * cos(c * 0.017) + 40 * sin((r + 2 * c) * 0.09));
    ter_grid_finish(g, false);
    return 0;
}

/* A mesh with its buffers (harness_sim.c allocates them). */
typedef struct mesh_buf {
    ter_mesh m;
} mesh_buf;

static int mesh_alloc(mesh_buf *b, const ter_vtra_params *p)
{
    return test_mesh_alloc(&b->m, p);
}

static void mesh_free(mesh_buf *b)
{
    test_mesh_free(&b->m);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* The topological and geometric checks every VTRA mesh must pass.
 * strict: the mesh is not clipped, so its only boundary is the outer square
 * of the outermost level, and the triangles tile that square exactly. */
static int check_mesh(const ter_mesh *m, const ter_grid *g, int strict)
{
    const size_t nv = m->vert_count, nt = m->tri_count;
    ENSURE(nv > 0 && nt > 0);
    const int L = m->p.levels, S = m->p.max_res << (L - 1);
    /* vertices: finite, on their lattice, inside the grid, distinct posts,
     * z the data (or the morph of the data and its coarse target) */
    uint64_t *key = malloc(sizeof *key * (nv > 3 * nt ? nv : 3 * nt) * 2);
    ENSURE(key);
    int rmin = INT32_MAX, rmax = INT32_MIN, cmin = INT32_MAX, cmax = INT32_MIN;
    for (size_t i = 0; i < nv; i++) {
        const ter_vertex *v = m->verts + i;
        int s = m->p.max_res << v->level;
        if (!(isfinite(v->x) && isfinite(v->y) && isfinite(v->z) && isfinite(v->nz)) ||
            v->row % s != 0 || v->col % s != 0 || v->row < 0 || v->col < 0 ||
            v->row >= g->rows || v->col >= g->cols) {
            fprintf(stderr, "vertex %zu bad: level %d row %d col %d z %g\n", i, v->level, v->row,
                    v->col, v->z);
            free(key);
            return 1;
        }
        double z0 = ter_post_depth(g, v->row, v->col);
        if (v->z0 != (float)z0 || !(v->morph >= 0 && v->morph <= 1) ||
            fabsf(v->z - (v->z0 + v->morph * (v->z1 - v->z0))) > 1e-3f ||
            (!m->p.morph && v->z != v->z0)) {
            fprintf(stderr, "vertex %zu z %g z0 %g data %g morph %g\n", i, v->z, v->z0, z0, v->morph);
            free(key);
            return 1;
        }
        /* world anchoring: x, y are the post's position */
        if (fabs(m->origin_x + v->x - (g->x0 + v->row * g->dy)) > 0.05 ||
            fabs(m->origin_y + v->y - (g->y0 + v->col * g->dx)) > 0.05) {
            fprintf(stderr, "vertex %zu not at its post\n", i);
            free(key);
            return 1;
        }
        key[i] = (uint64_t)(uint32_t)v->row << 32 | (uint32_t)v->col;
        if (v->row < rmin) rmin = v->row;
        if (v->row > rmax) rmax = v->row;
        if (v->col < cmin) cmin = v->col;
        if (v->col > cmax) cmax = v->col;
    }
    qsort(key, nv, sizeof *key, cmp_u64);
    for (size_t i = 1; i < nv; i++)
        if (key[i] == key[i - 1]) {
            fprintf(stderr, "duplicate vertex post\n");
            free(key);
            return 1;
        }
    /* triangles: counter-clockwise, non-degenerate; area sum */
    double area = 0;
    unsigned char *used = calloc(nv, 1);
    ENSURE(used);
    for (size_t t = 0; t < nt; t++) {
        const uint32_t *ix = m->index + 3 * t;
        if (ix[0] >= nv || ix[1] >= nv || ix[2] >= nv || ix[0] == ix[1] || ix[1] == ix[2] ||
            ix[0] == ix[2]) {
            fprintf(stderr, "triangle %zu bad index\n", t);
            free(key);
            free(used);
            return 1;
        }
        const ter_vertex *A = m->verts + ix[0], *B = m->verts + ix[1], *C = m->verts + ix[2];
        double a2 = (double)(B->col - A->col) * (C->row - A->row) -
                    (double)(C->col - A->col) * (B->row - A->row);
        if (!(a2 > 0)) {
            fprintf(stderr, "triangle %zu not counter-clockwise (area2 %g)\n", t, a2);
            free(key);
            free(used);
            return 1;
        }
        area += 0.5 * a2;
        for (int e = 0; e < 3; e++) {
            uint32_t a = ix[e], b = ix[(e + 1) % 3];
            used[a] = 1;
            /* directed edge key; the reverse must appear exactly once for an
             * interior edge */
            key[3 * t + e] = (uint64_t)a << 32 | b;
        }
    }
    for (size_t i = 0; i < nv; i++)
        if (!used[i]) {
            fprintf(stderr, "vertex %zu unused\n", i);
            free(key);
            free(used);
            return 1;
        }
    free(used);
    size_t ne = 3 * nt;
    qsort(key, ne, sizeof *key, cmp_u64);
    size_t boundary = 0;
    for (size_t i = 0; i < ne; i++) {
        if (i > 0 && key[i] == key[i - 1]) {
            fprintf(stderr, "directed edge used twice: overlap or fold\n");
            free(key);
            return 1;
        }
        uint64_t rev = key[i] << 32 | key[i] >> 32;
        if (!bsearch(&rev, key, ne, sizeof *key, cmp_u64)) {
            /* boundary edge: must be on the outer square (strict) */
            const ter_vertex *A = m->verts + (key[i] >> 32), *B = m->verts + (key[i] & 0xffffffffu);
            boundary++;
            if (strict && !((A->row == rmin && B->row == rmin) || (A->row == rmax && B->row == rmax) ||
                            (A->col == cmin && B->col == cmin) || (A->col == cmax && B->col == cmax))) {
                fprintf(stderr, "crack: boundary edge (%d,%d)-(%d,%d) inside the mesh\n", A->row,
                        A->col, B->row, B->col);
                free(key);
                return 1;
            }
            if (strict && (A->level != L - 1 || B->level != L - 1)) {
                fprintf(stderr, "boundary edge not on the outer level\n");
                free(key);
                return 1;
            }
        }
    }
    free(key);
    if (strict) {
        double side = (double)(2 * m->r0 - 1) * S;
        if (rmax - rmin != (int)side || cmax - cmin != (int)side) {
            fprintf(stderr, "outer square %d x %d, expected %g\n", rmax - rmin, cmax - cmin, side);
            return 1;
        }
        if (fabs(area - side * side) > 1e-6) {
            fprintf(stderr, "area %.3f != square %.3f: overlap or hole\n", area, side * side);
            return 1;
        }
        /* the outer boundary has exactly 4 (2 r0 - 1) edges */
        if (boundary != 4u * (2u * (unsigned)m->r0 - 1u)) {
            fprintf(stderr, "%zu boundary edges, expected %d\n", boundary, 4 * (2 * m->r0 - 1));
            return 1;
        }
    }
    return 0;
}

static uint32_t rng_state = 12345u;
static double rnd(void)
{
    rng_state = rng_state * 1664525u + 1013904223u;
    return (rng_state >> 8) * (1.0 / 16777216.0);
}

static const char *data_dir(void)
{
    static char d[1024];
    snprintf(d, sizeof d, "%s/../shared/data", test_source_dir());
    struct stat st;
    if (stat(d, &st) != 0) {
        printf("  note: %s absent, real-data checks skipped\n", d);
        return NULL;
    }
    return d;
}

/* --------------------------------------------------------------- tests */

static int test_formula_table(void)
{
    /* shared/docs/terrain.md section 0 */
    static const long tab[4][8] = {
        {65536, 28672, 10240, 3328, 1024, 304, 88, 25},
        {262144, 114688, 40960, 13312, 4096, 1216, 352, 100},
        {1048576, 458752, 163840, 53248, 16384, 4864, 1408, 400},
        {4194304, 1835008, 655360, 212992, 65536, 19456, 5632, 1600}};
    for (int i = 0; i < 4; i++)
        for (int L = 1; L <= 8; L++)
            ENSURE(ter_vtra_formula(128 << i, L, 1) == tab[i][L - 1]);
    ENSURE(ter_vtra_formula(512, 5, 1) == 16384);
    ENSURE(ter_vtra_formula(512, 4, 2) == 32 * 32 * 13);
    return 0;
}

static int test_counts_every_cell(void)
{
    /* Every cell of the thesis table (H 16..1024, L 1..8, core r0 >= 4) and
     * the r0 = 2 cells: capacity == formula; meshes up to 300k vertices are
     * built and counted on a grid large enough for H = 1024. */
    ter_grid g;
    ENSURE(synth(&g, 2049, 50) == 0);
    int built = 0;
    for (int H = 16; H <= 1024; H *= 2)
        for (int L = 1; L <= 8; L++) {
            ter_vtra_params p = ter_vtra_default();
            p.horizon = H;
            p.levels = L;
            long f = ter_vtra_formula(H, L, 1);
            size_t nv, nt, nb;
            long r0 = H >> (L - 1);
            if (r0 < 2) {
                ENSURE(ter_vtra_capacity(&p, &nv, &nt, &nb) == TER_ERR_ARG);
                continue;
            }
            ENSURE(ter_vtra_capacity(&p, &nv, &nt, &nb) == TER_OK);
            ENSURE((long)nv == f);
            if (nv > 300000)
                continue;
            mesh_buf b;
            ENSURE(mesh_alloc(&b, &p) == 0);
            ENSURE(ter_vtra_build(&g, &p, 123.0, -321.0, &b.m) == TER_OK);
            ENSURE((long)b.m.vert_count == f);
            ENSURE(b.m.tri_count == nt);
            ENSURE(!b.m.clipped);
            if (nv <= 20000 && check_mesh(&b.m, &g, 1)) {
                fprintf(stderr, "H %d L %d\n", H, L);
                mesh_free(&b);
                ter_grid_free(&g);
                return 1;
            }
            mesh_free(&b);
            built++;
        }
    ENSURE(built >= 30);
    ter_grid_free(&g);
    return 0;
}

static int test_topology_random(void)
{
    /* Many observers and configurations, morph on and off. */
    ter_grid g;
    ENSURE(synth(&g, 700, 60) == 0);
    static const int cfg[][3] = {{64, 3, 1}, {128, 4, 1}, {256, 5, 1}, {128, 3, 2},
                                 {64, 4, 1}, {32, 4, 1}, {256, 4, 4}, {16, 3, 1}};
    for (size_t c = 0; c < sizeof cfg / sizeof cfg[0]; c++)
        for (int morph = 0; morph <= 1; morph++) {
            ter_vtra_params p = {cfg[c][0], cfg[c][1], cfg[c][2], morph != 0, 0.3f};
            mesh_buf b;
            ENSURE(mesh_alloc(&b, &p) == 0);
            for (int trial = 0; trial < 12; trial++) {
                double x = (rnd() - 0.5) * 700 * 60 * 1.1, y = (rnd() - 0.5) * 700 * 60 * 1.1;
                ENSURE(ter_vtra_build(&g, &p, x, y, &b.m) == TER_OK);
                ENSURE(b.m.vert_count == (size_t)ter_vtra_formula(p.horizon, p.levels, p.max_res));
                if (check_mesh(&b.m, &g, 1)) {
                    fprintf(stderr, "cfg %zu morph %d at %g %g\n", c, morph, x, y);
                    mesh_free(&b);
                    ter_grid_free(&g);
                    return 1;
                }
                if (morph) { /* boundary posts of inner levels are fully morphed */
                    for (size_t i = 0; i < b.m.vert_count; i++) {
                        const ter_vertex *v = b.m.verts + i;
                        if (v->level == p.levels - 1)
                            ENSURE(v->morph == 0.0f);
                    }
                }
            }
            mesh_free(&b);
        }
    ter_grid_free(&g);
    return 0;
}

static int test_incremental_equals_full(void)
{
    /* Several flights (steps in metres per frame on a 50 m grid: fast,
     * cruise, diagonal back, a jump of several posts, a zig-zag) and two
     * configurations, morph on and off; after every frame the update equals
     * a full build, blocks included. */
    ter_grid g;
    ENSURE(synth(&g, 900, 50) == 0);
    static const double steps[][2] = {{37.3, -11.9}, {18.5, 11.5}, {0.9, 0.4},
                                      {-23.0, -41.0}, {160.0, -95.0}};
    static const int cfg[][3] = {{128, 4, 1}, {64, 3, 2}, {256, 5, 1}};
    int total_rebuilt = 0, frames = 0;
    for (size_t c = 0; c < sizeof cfg / sizeof cfg[0]; c++)
        for (int morph = 0; morph <= 1; morph++) {
            ter_vtra_params p = {cfg[c][0], cfg[c][1], cfg[c][2], morph != 0, 0.3f};
            mesh_buf a, b;
            ENSURE(mesh_alloc(&a, &p) == 0 && mesh_alloc(&b, &p) == 0);
            for (size_t st = 0; st < sizeof steps / sizeof steps[0]; st++) {
                double x = -3000 * (st % 2 ? -1 : 1), y = 1200;
                ENSURE(ter_vtra_build(&g, &p, x, y, &a.m) == TER_OK);
                for (int f = 0; f < 120; f++) {
                    double zig = (f / 10) % 2 ? -1 : 1;
                    x += steps[st][0] * (st == 4 ? zig : 1);
                    y += steps[st][1];
                    int nr;
                    ENSURE(ter_vtra_update(&a.m, x, y, &nr) == TER_OK);
                    total_rebuilt += nr;
                    frames++;
                    ENSURE(ter_vtra_build(&g, &p, x, y, &b.m) == TER_OK);
                    if (test_same_mesh(&a.m, &b.m)) {
                        fprintf(stderr, "cfg %zu morph %d flight %zu frame %d\n", c, morph, st, f);
                        return 1;
                    }
                    if (f % 40 == 0 && check_mesh(&a.m, &g, 1))
                        return 1;
                }
            }
            mesh_free(&a);
            mesh_free(&b);
        }
    printf("  levels touched: %d in %d frames\n", total_rebuilt, frames);
    ENSURE(total_rebuilt > 0);
    ter_grid_free(&g);
    return 0;
}

static int test_morph_continuous(void)
{
    /* G4: at constant speed no vertex's z jumps between frames beyond what
     * the continuous morph allows; lattice posts never move (no swimming). */
    ter_grid g;
    ENSURE(synth(&g, 800, 50) == 0);
    ter_vtra_params p = {128, 4, 1, true, 0.3f};
    mesh_buf a;
    ENSURE(mesh_alloc(&a, &p) == 0);
    size_t n = (size_t)g.rows * g.cols;
    float *prev = malloc(n * sizeof *prev);
    unsigned char *lev = malloc(n);
    ENSURE(prev && lev);
    memset(lev, 0xff, n);
    double x = -5000, y = -4000, step = 7.0;
    double worst = 0;
    for (int f = 0; f < 300; f++) {
        ENSURE(ter_vtra_update(&a.m, x, y, NULL) == TER_OK || ter_vtra_build(&g, &p, x, y, &a.m) == TER_OK);
        if (f == 0)
            ENSURE(ter_vtra_build(&g, &p, x, y, &a.m) == TER_OK);
        for (size_t i = 0; i < a.m.vert_count; i++) {
            const ter_vertex *v = a.m.verts + i;
            size_t k = (size_t)v->row * g.cols + v->col;
            if (lev[k] == v->level) {
                /* same post, same level: dz bounded by |z1 - z0| times the
                 * largest morph change a move of `step` m can cause */
                double s = (double)(p.max_res << v->level) * g.dy;
                double dmax = fabs(v->z1 - v->z0) * (step * 1.5 / s) / (p.morph_band * a.m.r0) + 1e-3;
                double dz = fabs(v->z - prev[k]);
                if (dz > dmax) {
                    fprintf(stderr, "pop %g > %g at level %d\n", dz, dmax, v->level);
                    return 1;
                }
                if (dz > worst)
                    worst = dz;
            }
        }
        memset(lev, 0xff, n);
        for (size_t i = 0; i < a.m.vert_count; i++) {
            const ter_vertex *v = a.m.verts + i;
            size_t k = (size_t)v->row * g.cols + v->col;
            lev[k] = (unsigned char)v->level;
            prev[k] = v->z;
        }
        x += step;
        y += step * 0.6;
    }
    printf("  largest same-post z change per frame: %.3f m\n", worst);
    free(prev);
    free(lev);
    mesh_free(&a);
    ter_grid_free(&g);
    return 0;
}

static int test_clipped_small_grid(void)
{
    ter_grid g;
    ENSURE(synth(&g, 130, 100) == 0);
    ter_vtra_params p = {256, 4, 1, true, 0.3f};
    mesh_buf b;
    ENSURE(mesh_alloc(&b, &p) == 0);
    ENSURE(ter_vtra_build(&g, &p, 0, 0, &b.m) == TER_OK);
    ENSURE(b.m.clipped);
    ENSURE(b.m.vert_count < (size_t)ter_vtra_formula(256, 4, 1));
    ENSURE(check_mesh(&b.m, &g, 0) == 0);
    /* the near-edge case: observer outside the grid is clamped */
    ENSURE(ter_vtra_build(&g, &p, 1e6, -1e6, &b.m) == TER_OK);
    ENSURE(check_mesh(&b.m, &g, 0) == 0);
    mesh_free(&b);
    /* a horizon that fits: observer at the grid's corner, block clamped */
    ter_vtra_params q = {32, 3, 1, true, 0.3f};
    ENSURE(mesh_alloc(&b, &q) == 0);
    ENSURE(ter_vtra_build(&g, &q, -1e5, 1e5, &b.m) == TER_OK);
    ENSURE(!b.m.clipped);
    ENSURE(check_mesh(&b.m, &g, 1) == 0);
    mesh_free(&b);
    ter_grid_free(&g);
    return 0;
}

static int test_bad_params(void)
{
    ter_vtra_params p = ter_vtra_default();
    p.horizon = 100;
    ENSURE(ter_vtra_capacity(&p, NULL, NULL, NULL) == TER_ERR_ARG);
    p = ter_vtra_default();
    p.max_res = 3;
    ENSURE(ter_vtra_capacity(&p, NULL, NULL, NULL) == TER_ERR_ARG);
    p = ter_vtra_default();
    p.levels = 8; /* 256 / 128 = 2: allowed (r0 = 2) */
    ENSURE(ter_vtra_capacity(&p, NULL, NULL, NULL) == TER_OK);
    p.levels = 9;
    ENSURE(ter_vtra_capacity(&p, NULL, NULL, NULL) == TER_ERR_ARG);
    /* a too-small caller buffer */
    ter_grid g;
    ENSURE(synth(&g, 600, 50) == 0);
    p = ter_vtra_default();
    ter_mesh m;
    memset(&m, 0, sizeof m);
    ter_vertex v[4];
    uint32_t ix[12];
    ter_block bl[2];
    m.verts = v; m.vert_cap = 4; m.index = ix; m.tri_cap = 4; m.blocks = bl; m.block_cap = 2;
    ENSURE(ter_vtra_build(&g, &p, 0, 0, &m) == TER_ERR_CAPACITY);
    ter_grid_free(&g);
    return 0;
}

static int test_culling(void)
{
    ter_grid g;
    ENSURE(synth(&g, 1100, 50) == 0);
    ter_vtra_params p = {256, 5, 1, false, 0.3f};
    mesh_buf b;
    ENSURE(mesh_alloc(&b, &p) == 0);
    ENSURE(ter_vtra_build(&g, &p, 0, 0, &b.m) == TER_OK);
    uint32_t *out = malloc(12 * b.m.tri_count);
    ENSURE(out);
    for (int h = 0; h < 8; h++) {
        double heading = h * 0.8 - 3.0, fov = 90 * TER_DEG;
        ter_cull_stats st;
        size_t k = ter_cull(&b.m, true, heading, fov, NULL, out, b.m.tri_count, &st);
        ENSURE(k == st.tris_out && k > 0 && k < b.m.tri_count);
        ENSURE(st.verts_removed_sector > 0 && st.verts_removed_frustum == 0);
        ENSURE(st.verts_out + st.verts_removed_sector == b.m.vert_count);
        /* every vertex in the view wedge is kept */
        for (size_t i = 0; i < b.m.vert_count; i++) {
            const ter_vertex *v = b.m.verts + i;
            double dr = v->row - b.m.pr, dc = v->col - b.m.pc;
            double az = atan2(dc, dr) - heading;
            while (az > TER_PI) az -= 2 * TER_PI;
            while (az < -TER_PI) az += 2 * TER_PI;
            if (fabs(az) < 0.5 * fov - 1e-9 && (dr * dr + dc * dc) > 1)
                ENSURE(v->flags & TER_VERT_VISIBLE);
        }
        /* frustum: a camera 200 m above the floor looking along the heading */
        double fz = ter_depth(&g, 0, 0) - 200;
        ter_frustum fr = {0, 0, fz, heading, -20 * TER_DEG, 90 * TER_DEG, 60 * TER_DEG, 1e9};
        k = ter_cull(&b.m, true, heading, fov, &fr, out, b.m.tri_count, &st);
        printf("  heading %5.1f deg: sector keeps %zu, frustum %zu of %zu vertices\n",
               heading / TER_DEG, b.m.vert_count - st.verts_removed_sector, st.verts_out,
               b.m.vert_count);
        ENSURE(st.verts_out <= (size_t)(0.4 * (double)b.m.vert_count)); /* G1 */
        ENSURE(st.verts_removed_frustum > 0);
        /* conservative: a vertex inside the frustum (and the sector) is kept */
        double cp = cos(fr.pitch), sp = sin(fr.pitch);
        for (size_t i = 0; i < b.m.vert_count; i++) {
            const ter_vertex *v = b.m.verts + i;
            double q[3] = {b.m.origin_x + v->x - fr.x, b.m.origin_y + v->y - fr.y, v->z - fr.z};
            double fw = cp * (cos(heading) * q[0] + sin(heading) * q[1]) - sp * q[2];
            double rt = -sin(heading) * q[0] + cos(heading) * q[1];
            double dn = sp * (cos(heading) * q[0] + sin(heading) * q[1]) + cp * q[2];
            if (fw > 1 && fabs(rt) < fw * tan(0.5 * fr.hfov) * 0.999 &&
                fabs(dn) < fw * tan(0.5 * fr.vfov) * 0.999)
                ENSURE(v->flags & TER_VERT_VISIBLE);
        }
    }
    free(out);
    mesh_free(&b);
    ter_grid_free(&g);
    return 0;
}

static int test_queries(void)
{
    ter_grid g;
    ENSURE(ter_grid_create(&g, 101, 81, 10, 20) == TER_OK);
    for (int r = 0; r < g.rows; r++)
        for (int c = 0; c < g.cols; c++) /* a plane: depth = 100 + 0.1 x - 0.05 y */
            g.elev[(long)r * g.cols + c] = (float)-(100 + 0.1 * (g.x0 + r * g.dy) - 0.05 * (g.y0 + c * g.dx));
    ter_grid_finish(&g, false);
    ENSURE_NEAR(ter_depth(&g, 0, 0), 100, 1e-4);
    ENSURE_NEAR(ter_depth(&g, 123.4, -222.2), 100 + 12.34 + 11.11, 1e-3);
    ENSURE(isnan(ter_depth(&g, 1e5, 0)));
    float n[3];
    ter_depth_normal(&g, 10, 10, n);
    /* slope: depth rises 0.1 per m north, so the up normal tilts north */
    ENSURE(n[2] < 0 && n[0] > 0 && n[1] < 0);
    ENSURE_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1, 1e-3);
    ter_grid_free(&g);
    ENSURE(ter_grid_flat(&g, 201, 201, 5, 5, 100) == TER_OK);
    double o[3] = {0, 0, 10}, d[3] = {sqrt(0.5), 0, sqrt(0.5)}, t;
    ENSURE(ter_ray(&g, o, d, 500, &t));
    ENSURE_NEAR(t, 90 * sqrt(2.0), 2e-3);
    double up[3] = {0, 0, -1};
    ENSURE(!ter_ray(&g, o, up, 500, &t));
    double dn[3] = {0, 0, 1};
    ENSURE(ter_ray(&g, o, dn, 500, &t));
    ENSURE_NEAR(t, 90, 2e-3);
    ENSURE(!ter_ray(&g, o, dn, 50, &t)); /* out of range */
    ter_grid_free(&g);
    return 0;
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return 1;
    fputs(text, f);
    return fclose(f) != 0;
}

static int test_text_grid(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/t.grid", test_tmp_dir());
    ENSURE(write_file(path, "auvsim-grid 1\n# a comment\ncols 3\nrows 2\ndx 10\ndy 20\n"
                            "first_row north\nvalues depth\nnodata -9999\ndata\n"
                            "1 2 3\n4 -9999 6\n") == 0);
    ter_grid g;
    ter_error e;
    ENSURE(ter_load(&g, path, &e) == TER_OK);
    ENSURE(g.cols == 3 && g.rows == 2 && g.dx == 10 && g.dy == 20);
    ENSURE_NEAR(ter_post_depth(&g, 1, 0), 1, 0); /* north row is row 1 */
    ENSURE_NEAR(ter_post_depth(&g, 0, 2), 6, 0);
    ENSURE(g.report.voids_filled == 1 && (g.flags[1] & TER_POST_FILLED));
    ENSURE(isfinite(g.elev[1]));
    ENSURE(g.report.land_posts == 0);
    /* round trip */
    char p2[512];
    snprintf(p2, sizeof p2, "%s/t2.grid", test_tmp_dir());
    ENSURE(ter_save_text(&g, p2, &e) == TER_OK);
    ter_grid h;
    ENSURE(ter_load(&h, p2, &e) == TER_OK);
    ENSURE(h.rows == g.rows && memcmp(h.elev, g.elev, sizeof(float) * 6) == 0);
    ter_grid_free(&h);
    ter_grid_free(&g);
    /* errors name the file and line */
    static const struct { const char *text, *msg; } bad[] = {
        {"auvsim-grid 1\ncols 3\nrows 2\ndx 1\ndy 1\ndata\n1 2 3\n", ":7: truncated"},
        {"auvsim-grid 1\ncols 3\nrows 2\ndx 1\ndy 1\ndata\n1 2 3\n4 x 6\n", ":8: bad number"},
        {"auvsim-grid 1\ncols 3\nrows 2\ndx 1\ndy 1\ndata\n1 2 3\n4 5\n", ":8: expected 3 values"},
        {"auvsim-grid 1\ncols 3\nrows 2\nwibble 1\n", ":4: unknown key"},
        {"auvsim-grid 1\ncols 1\n", ":2: cols must be"},
        {"hello\n", ":1: not an auvsim grid"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ENSURE(write_file(path, bad[i].text) == 0);
        ENSURE(ter_load_text(&g, path, &e) == TER_ERR_FORMAT);
        if (!strstr(e.msg, bad[i].msg) || strncmp(e.msg, path, strlen(path)) != 0) {
            fprintf(stderr, "message '%s' lacks '%s'\n", e.msg, bad[i].msg);
            return 1;
        }
        ENSURE(g.elev == NULL);
    }
    ENSURE(ter_load(&g, "/nonexistent/x.grid", &e) == TER_ERR_IO);
    ENSURE(strstr(e.msg, "/nonexistent/x.grid: ") == e.msg);
    return 0;
}

static int test_raw_and_ascii(void)
{
    char path[512], hdr[600];
    snprintf(path, sizeof path, "%s/r.f32", test_tmp_dir());
    snprintf(hdr, sizeof hdr, "%s.hdr", path);
    float v[12];
    for (int i = 0; i < 12; i++)
        v[i] = (float)(-10 - i);
    FILE *f = fopen(path, "wb");
    ENSURE(f && fwrite(v, 4, 12, f) == 12 && fclose(f) == 0);
    ENSURE(write_file(hdr, "cols 4\nrows 3\ndx 5\ndy 5\nfirst_row south\n") == 0);
    ter_grid g;
    ter_error e;
    ENSURE(ter_load(&g, path, &e) == TER_OK);
    ENSURE(g.cols == 4 && g.rows == 3);
    ENSURE_NEAR(ter_post_depth(&g, 2, 3), 21, 0);
    ter_grid_free(&g);
    ENSURE(write_file(hdr, "cols 5\nrows 3\ndx 5\ndy 5\n") == 0);
    ENSURE(ter_load(&g, path, &e) == TER_ERR_FORMAT && strstr(e.msg, "truncated"));
    /* ESRI ASCII through the built-in reader */
    snprintf(path, sizeof path, "%s/a.asc", test_tmp_dir());
    ENSURE(write_file(path, "ncols 3\nnrows 2\nxllcorner 1000\nyllcorner 2000\ncellsize 30\n"
                            "NODATA_value -32767\n1 2 3\n-32767 5 6\n") == 0);
    ENSURE(ter_load_esri_ascii(&g, path, &e) == TER_OK);
    ENSURE(g.rows == 2 && g.cols == 3 && g.dx == 30);
    ENSURE_NEAR(g.elev[3], 1, 0); /* north row first in the file -> row 1 */
    ENSURE(g.report.voids_filled == 1);
    ENSURE(g.geo.crs == TER_CRS_PROJECTED && g.geo.east0 == 1015 && g.geo.north0 == 2015);
    ter_grid_free(&g);
    ENSURE(write_file(path, "ncols 3\nnrows 2\nxllcorner 1000\nyllcorner 2000\ncellsize 30\n1 2 3\n4\n") == 0);
    ENSURE(ter_load_esri_ascii(&g, path, &e) == TER_ERR_FORMAT && strstr(e.msg, "truncated"));
    return 0;
}

/* An all-integer ESRI ASCII grid with a post beyond an Int32
 * (tests/grids/int_wrap.asc: 4294967396 in the middle). GDAL's AAIGrid
 * driver reads such a grid as Int32 and wrapped that post to 100 m: a
 * reef in the canyon, silently. It must be the number the file has, refused
 * by the posts' check, through GDAL (ter_load) and the built-in reader alike;
 * the same grid with the post at -44 m loads with every depth as written. */
static int test_esri_ascii_integers(void)
{
    char path[600];
    snprintf(path, sizeof path, "%s/tests/grids/int_wrap.asc", test_source_dir());
    ter_grid g;
    ter_error e;
    ENSURE(ter_load(&g, path, &e) == TER_ERR_FORMAT);
    printf("  %s\n", e.msg);
    ENSURE(strstr(e.msg, "row 1 from the south, column 1 from the west is 4.29497e+09 m"));
    ENSURE(ter_load_esri_ascii(&g, path, &e) == TER_ERR_FORMAT);
    ENSURE(strstr(e.msg, "is 4.29497e+09 m"));
    snprintf(path, sizeof path, "%s/int_ok.asc", test_tmp_dir());
    ENSURE(write_file(path, "ncols 3\nnrows 3\nxllcorner 500000\nyllcorner 4000000\ncellsize "
                            "10\n-40 -41 -42\n-43 -44 -45\n-46 -47 -48\n") == 0);
    ENSURE(ter_load(&g, path, &e) == TER_OK);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            ENSURE_NEAR(ter_post_depth(&g, r, c), 46 - 3 * r + c, 0); /* row 0 the south */
    ter_grid_free(&g);
    return 0;
}

static int test_spikes_and_land(void)
{
    ter_grid g;
    ENSURE(ter_grid_create(&g, 60, 60, 100, 100) == TER_OK);
    for (int r = 0; r < 60; r++)
        for (int c = 0; c < 60; c++)
            g.elev[r * 60 + c] = (float)(-20.0 * c + 300); /* land on the west */
    int spikes = 0;
    for (int r = 30; r < 35; r++)
        for (int c = 40; c < 43; c++) {
            g.elev[r * 60 + c] = -6200.0f;
            spikes++;
        }
    g.elev[10 * 60 + 50] = NAN;
    ter_grid_finish(&g, true);
    printf("  spikes fixed %ld of %d planted\n", g.report.spikes_fixed, spikes);
    ENSURE(g.report.spikes_fixed == spikes);
    ENSURE(g.report.voids_filled == 1);
    ENSURE(g.emin > -1000);
    ENSURE(g.report.land_posts == 60 * 15); /* c < 15 is land */
    ENSURE(g.flags[0] & TER_POST_LAND);
    ter_grid_free(&g);
    return 0;
}

/* The void fill as it was before issue 18 (every pass swept every remaining
 * void: voids x passes), kept as the reference the breadth-first fill must
 * equal bit for bit. */
static int reference_fill(float *z, int R, int C)
{
    long n = 0, N = (long)R * C;
    long *list = malloc(sizeof *list * (size_t)N);
    float *val = malloc(sizeof *val * (size_t)N);
    for (long i = 0; i < N; i++)
        if (!isfinite(z[i]))
            list[n++] = i;
    int passes = 0;
    while (n > 0) {
        long m = 0, done = 0;
        for (long k = 0; k < n; k++) {
            long i = list[k];
            int r = (int)(i / C), c = (int)(i % C);
            double s = 0;
            int cnt = 0;
            for (int dr = -1; dr <= 1; dr++)
                for (int dc = -1; dc <= 1; dc++) {
                    int rr = r + dr, cc = c + dc;
                    if ((dr || dc) && rr >= 0 && rr < R && cc >= 0 && cc < C) {
                        float v = z[(long)rr * C + cc];
                        if (isfinite(v)) {
                            s += v;
                            cnt++;
                        }
                    }
                }
            val[k] = cnt ? (float)(s / cnt) : NAN;
        }
        for (long k = 0; k < n; k++) {
            if (isfinite(val[k])) {
                z[list[k]] = val[k];
                done++;
            } else {
                list[m++] = list[k];
            }
        }
        passes++;
        n = m;
        if (done == 0)
            break;
    }
    free(list);
    free(val);
    return passes;
}

static int test_void_fill_matches_diffusion(void)
{
    srand(18);
    int cases = 0;
    for (int t = 0; t < 400; t++) {
        const int R = 2 + rand() % 40, C = 2 + rand() % 40;
        ter_grid g;
        ENSURE(ter_grid_create(&g, C, R, 10, 10) == TER_OK);
        const long N = (long)R * C;
        const int pattern = t % 4, keep = 1 + rand() % 100; /* percent valid */
        for (long i = 0; i < N; i++) {
            int valid = pattern == 0   ? rand() % 100 < keep
                        : pattern == 1 ? i == (long)(rand() % N) /* ~one valid */
                        : pattern == 2 ? (i % C) % 7 == 0       /* stripes */
                                       : rand() % 100 < keep;
            g.elev[i] = valid ? (float)(-50.0 - 40.0 * rand() / RAND_MAX) : NAN;
        }
        g.elev[rand() % N] = -42.0f; /* at least one valid post */
        float *ref = malloc(sizeof *ref * (size_t)N);
        memcpy(ref, g.elev, sizeof *ref * (size_t)N);
        const int passes = reference_fill(ref, R, C);
        long voids = 0;
        for (long i = 0; i < N; i++)
            voids += !isfinite(g.elev[i]);
        ter_grid_finish(&g, false);
        ENSURE(memcmp(ref, g.elev, sizeof *ref * (size_t)N) == 0);
        ENSURE(g.report.voids_filled == voids);
        ENSURE(g.report.void_passes == (voids ? passes : 0));
        for (long i = 0; i < N; i++)
            ENSURE((g.flags[i] & ~(TER_POST_LAND | TER_POST_FILLED)) == 0);
        free(ref);
        ter_grid_free(&g);
        cases++;
    }
    printf("  void fill equal to the old diffusion on %d random grids\n", cases);
    /* A grid with too few valid posts is refused by the loaders (1 in 200). */
    char path[512];
    snprintf(path, sizeof path, "%s/voids.grid", test_tmp_dir());
    FILE *f = fopen(path, "w");
    ENSURE(f != NULL);
    fprintf(f, "auvsim-grid 1\ncols 20\nrows 10\ndx 1\ndy 1\nnodata -9999\ndata\n");
    for (int r = 0; r < 10; r++)
        for (int c = 0; c < 20; c++)
            fprintf(f, "%s%s", r == 3 && c == 4 ? "-5" : "-9999", c == 19 ? "\n" : " ");
    ENSURE(fclose(f) == 0);
    ter_grid g;
    ter_error e;
    ENSURE(ter_load(&g, path, &e) == TER_ERR_FORMAT);
    ENSURE(strstr(e.msg, "only 1 of 200 posts hold data") && strncmp(e.msg, path, strlen(path)) == 0);
    ENSURE(g.elev == NULL);
    return 0;
}

static int test_shared_data(void)
{
    const char *dir = data_dir();
    if (!dir)
        return 0;
    if (!ter_have_gdal()) {
        printf("  note: built without GDAL; only the ESRI ASCII file is checked\n");
    }
    static const char *files[] = {
        "monterey_bay_ncei13_540x540.tif", "monterey_bay_gebco2021_130x142.asc",
        "n33_w116_3arc_v2.dt1",
        "moss_landing_canyon_head_tiles/MontereyBay.R_-121.825_-121.815_36.790_36.800.epsg3857.tif"};
    ter_vtra_params p = {64, 3, 1, true, 0.3f};
    mesh_buf b;
    ENSURE(mesh_alloc(&b, &p) == 0);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        struct stat st;
        if (stat(path, &st) != 0) {
            printf("  note: %s absent\n", files[i]);
            continue;
        }
        if (!ter_have_gdal() && !strstr(files[i], ".asc"))
            continue;
        ter_grid g;
        ter_error e;
        if (ter_load(&g, path, &e) != TER_OK) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        printf("  %s: %d x %d, %.1f x %.1f m, %s, voids %ld, spikes %ld, land %ld, flipped %d\n",
               files[i], g.cols, g.rows, g.dx, g.dy, g.report.format, g.report.voids_filled,
               g.report.spikes_fixed, g.report.land_posts, g.report.flipped);
        ENSURE(isfinite(g.emin) && isfinite(g.emax));
        for (int t = 0; t < 5; t++) {
            double x = (rnd() - 0.5) * g.rows * g.dy, y = (rnd() - 0.5) * g.cols * g.dx;
            ENSURE(ter_vtra_build(&g, &p, x, y, &b.m) == TER_OK);
            ENSURE(check_mesh(&b.m, &g, !b.m.clipped) == 0);
        }
        if (strstr(files[i], "gebco")) {
            ENSURE(g.report.spikes_fixed >= 10);
            ENSURE(g.emin > -3500); /* the -6313 m artifact is gone */
            ENSURE(g.geo.crs == TER_CRS_GEOGRAPHIC);
        }
        if (strstr(files[i], "ncei13")) {
            ENSURE(g.geo.crs == TER_CRS_GEOGRAPHIC);
            ENSURE(g.report.flipped);
            /* -121.95 / 36.70 is about -100 m on the shelf (data README) */
            int c = (int)lround((-121.95 - g.geo.east0) / g.geo.step_e);
            int r = (int)lround((36.70 - g.geo.north0) / g.geo.step_n);
            ENSURE_NEAR(ter_post_depth(&g, r, c), 100, 25);
            c = (int)lround((-122.2 - g.geo.east0) / g.geo.step_e);
            r = (int)lround((36.6 - g.geo.north0) / g.geo.step_n);
            ENSURE_NEAR(ter_post_depth(&g, r, c), 1559, 60);
            ENSURE(g.dx > 150 && g.dx < 180 && g.dy > 195 && g.dy < 215);
        }
        if (strstr(files[i], "dt1")) {
            ENSURE(g.cols == 1201 && g.rows == 1201);
            ENSURE(g.emin > -100 && g.emax < 1700);
        }
        if (strstr(files[i], "epsg3857")) {
            ENSURE(!g.report.flipped); /* south-up: row 0 is already south */
            ENSURE(g.dx > 7.5 && g.dx < 9.5);  /* 10.31 m Mercator x cos(36.8) */
            ENSURE(g.emax < 0);
        }
        ter_grid_free(&g);
    }
    mesh_free(&b);
    /* a corrupt GeoTIFF is a clear error */
    if (ter_have_gdal()) {
        char src[1200], path[512];
        snprintf(src, sizeof src, "%s/%s", dir, files[0]);
        snprintf(path, sizeof path, "%s/cut.tif", test_tmp_dir());
        FILE *in = fopen(src, "rb"), *out = fopen(path, "wb");
        ENSURE(in && out);
        char buf[4096];
        size_t n = fread(buf, 1, sizeof buf, in);
        fwrite(buf, 1, n, out);
        fclose(in);
        fclose(out);
        ter_grid g;
        ter_error e;
        ENSURE(ter_load(&g, path, &e) == TER_ERR_FORMAT);
        ENSURE(strncmp(e.msg, path, strlen(path)) == 0);
    }
    return 0;
}

static int test_bay(void)
{
    ter_bay_desc d = ter_bay_default();
    ENSURE(d.posts >= 4097 && d.spacing >= 50 && d.spacing <= 100);
    /* the default bay's landmarks are the documented constants */
    ter_bay_landmark lm[TER_BAY_LANDMARKS];
    ENSURE(ter_bay_landmarks(&d, lm, TER_BAY_LANDMARKS) == TER_BAY_LANDMARKS);
    ENSURE(!strcmp(lm[0].name, "origin") && lm[0].x == 0 && lm[0].y == 0);
    ENSURE(!strcmp(lm[1].name, "canyon_head"));
    ENSURE_NEAR(lm[1].x, TER_BAY_CANYON_HEAD_X, 0.5);
    ENSURE_NEAR(lm[1].y, TER_BAY_CANYON_HEAD_Y, 0.5);
    ENSURE(ter_bay_landmarks(&d, NULL, 0) == TER_BAY_LANDMARKS);
    d.posts = 1025;
    d.spacing = 300; /* the same bay, coarser */
    ter_grid a, b;
    ENSURE(ter_bay_generate(&a, &d) == TER_OK && ter_bay_generate(&b, &d) == TER_OK);
    ENSURE(memcmp(a.elev, b.elev, sizeof(float) * 1025 * 1025) == 0); /* deterministic */
    ter_grid_free(&b);
    ENSURE(ter_bay_landmarks(&d, lm, TER_BAY_LANDMARKS) == TER_BAY_LANDMARKS);
    for (int i = 0; i < TER_BAY_LANDMARKS; i++)
        printf("  %-18s %9.0f %9.0f m: depth %7.1f m\n", lm[i].name, lm[i].x, lm[i].y,
               ter_depth(&a, lm[i].x, lm[i].y));
    /* the start is in the water over the shelf, 50-150 m deep, and the whole
     * 1.2 km box the demo flies is sea */
    double z0 = ter_depth(&a, 0, 0);
    ENSURE(z0 > 50 && z0 < 150);
    for (double x = -600; x <= 1200; x += 300)
        for (double y = -600; y <= 1200; y += 300)
            ENSURE(ter_depth(&a, x, y) > 30);
    /* the coast is east of the start, within 15 km; land beyond it */
    double coast = 0;
    for (double y = 0; y < 30000; y += 100)
        if (ter_depth(&a, 0, y) < 0) {
            coast = y;
            break;
        }
    ENSURE(coast > 5000 && coast < 15000);
    ENSURE(ter_depth(&a, 0, 0.45 * 1024 * 300) < 0);
    /* deep water in the west, and most of the grid is sea */
    ENSURE(ter_depth(&a, 0, -0.45 * 1024 * 300) > 3000);
    ENSURE(a.report.land_posts > 100000 && a.report.land_posts < 1025L * 1025 * 45 / 100);
    /* the canyon: its head is near the start and deeper than the shelf
     * around it; down the axis every landmark is deeper than the one before
     * and at least 150 m deeper than the floor 5 km to either side */
    ENSURE(hypot(lm[1].x, lm[1].y) < 5000);
    double prev = z0;
    for (int i = 1; i <= 5; i++) {
        double z = ter_depth(&a, lm[i].x, lm[i].y);
        ENSURE(z > prev);
        prev = z;
        if (i >= 2 && i <= 4) {
            ENSURE(z > ter_depth(&a, lm[i].x - 5000, lm[i].y) + 150);
            ENSURE(z > ter_depth(&a, lm[i].x + 5000, lm[i].y) + 150);
        }
    }
    ENSURE(ter_depth(&a, lm[1].x, lm[1].y) > z0 + 60);
    ENSURE(ter_depth(&a, lm[6].x, lm[6].y) > 2800); /* the fan, on the abyssal plain */
    ENSURE(ter_depth(&a, lm[7].x, lm[7].y) < 30);  /* the beach east of the start */
    ENSURE(isfinite(a.emin) && a.emax > 100);
    ter_grid_free(&a);
    return 0;
}

static int test_auto_resolution(void)
{
    ter_auto_params p = ter_auto_default();
    /* horizon doubles with altitude; hysteresis stops flicker */
    ENSURE(ter_auto_horizon(&p, 64, 10, 0) == 64);
    ENSURE(ter_auto_horizon(&p, 64, 120, 0) == 256);
    ENSURE(ter_auto_horizon(&p, 64, 1e6, 0) == 1024);
    int h = 64, changes = 0;
    for (int i = 0; i < 200; i++) {
        int h2 = ter_auto_horizon(&p, h, 100 + 5 * sin(i * 0.7), 0); /* around 100 m */
        changes += h2 != h;
        h = h2;
    }
    ENSURE(changes <= 1);
    ENSURE(ter_auto_horizon(&p, 256, 120, 0.8) == 128); /* steep: halve */
    /* levels from frame time: cost proportional to vertices */
    ter_auto_state s = {256, 2, 0, 0};
    double cost = 16.7 / 20000.0; /* ms per vertex: L = 4 fits 60 Hz */
    int changed = 0, last_change = -1000, min_gap = 1000000;
    for (int f = 0; f < 1200; f++) {
        if (f == 600)
            cost *= 3; /* a load change */
        double ms = 1.0 + cost * (double)ter_vtra_formula(s.horizon, s.levels, 1);
        ter_auto_state n = ter_auto_step(&p, s, 10, 0, ms, 1.0 / 60);
        if (n.levels != s.levels) {
            changed++;
            if (last_change >= 0 && f - last_change < min_gap)
                min_gap = f - last_change;
            last_change = f;
        }
        s = n;
    }
    ENSURE(changed >= 2);
    ENSURE(min_gap >= 60);          /* at most one change per second */
    ENSURE(last_change < 600 + 200); /* settled after the load change */
    double ms = 1.0 + cost * (double)ter_vtra_formula(s.horizon, s.levels, 1);
    ENSURE(ms < p.target_ms * (1 + p.band));
    return 0;
}

/* Paging: a 2x2... 4x4 mosaic cut from one grid with shared edges, written as
 * text grid files and loaded by the pager's thread. */
typedef struct mosaic {
    const ter_grid *src;
    int n;
    char dir[256];
} mosaic;

static int load_cell(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    mosaic *mo = user;
    char path[512];
    snprintf(path, sizeof path, "%s/cell_%d_%d.grid", mo->dir, ci, cj);
    return ter_load(out, path, err) != TER_OK;
}

static int test_paging(void)
{
    const int n = 65, cells = 4, N = cells * (n - 1) + 1;
    ter_grid src;
    ENSURE(synth(&src, N, 50) == 0);
    mosaic mo = {&src, n, ""};
    snprintf(mo.dir, sizeof mo.dir, "%s", test_tmp_dir());
    for (int ci = 0; ci < cells; ci++)
        for (int cj = 0; cj < cells; cj++) {
            ter_grid c;
            ENSURE(ter_grid_create(&c, n, n, 50, 50) == TER_OK);
            for (int r = 0; r < n; r++)
                memcpy(c.elev + r * n, src.elev + (long)(ci * (n - 1) + r) * N + cj * (n - 1),
                       sizeof(float) * n);
            char path[512];
            ter_error e;
            snprintf(path, sizeof path, "%s/cell_%d_%d.grid", mo.dir, ci, cj);
            ENSURE(ter_save_text(&c, path, &e) == TER_OK);
            ter_grid_free(&c);
        }
    ter_pager_desc d = {n, cells, cells, 50, 50, src.x0, src.y0, load_cell, &mo, 18, 4000, 1000, 0, 0};
    ter_error e;
    ter_pager *pg = ter_pager_create(&d, &e);
    ENSURE(pg);
    ENSURE(ter_pager_window(pg, NULL) == NULL);
    /* observer in cell (1, 1), then walk into (1, 2) and (2, 2) */
    double pos[3][2] = {{1.5, 1.5}, {1.5, 2.5}, {2.4, 2.6}};
    unsigned lastgen = 0;
    ter_vtra_params p = {64, 3, 1, true, 0.3f};
    mesh_buf b;
    ENSURE(mesh_alloc(&b, &p) == 0);
    for (int s = 0; s < 3; s++) {
        double x = src.x0 + pos[s][0] * (n - 1) * 50, y = src.y0 + pos[s][1] * (n - 1) * 50;
        ter_pager_update(pg, x, y, 3.0);
        ter_pager_wait(pg);
        unsigned gen;
        const ter_grid *w = ter_pager_window(pg, &gen);
        ENSURE(w && gen > lastgen);
        lastgen = gen;
        ENSURE(w->rows == 3 * (n - 1) + 1);
        /* the window equals the source grid wherever cells exist: shared
         * posts de-duplicated, nothing shifted at a seam */
        int wi = (int)pos[s][0] - 1, wj = (int)pos[s][1] - 1;
        long bad = 0;
        for (int r = 0; r < w->rows; r++)
            for (int c = 0; c < w->cols; c++) {
                int sr = wi * (n - 1) + r, sc = wj * (n - 1) + c;
                float expect = sr < N && sc < N ? src.elev[(long)sr * N + sc] : -4000.0f;
                bad += fabsf(w->elev[(long)r * w->cols + c] - expect) > 1e-3f;
            }
        ENSURE(bad == 0);
        /* same world frame as the source */
        ENSURE_NEAR(ter_depth(w, x + 10, y - 7), ter_depth(&src, x + 10, y - 7), 1e-3);
        /* a VTRA mesh across the seams has no crack */
        ENSURE(ter_vtra_build(w, &p, x, y, &b.m) == TER_OK);
        ENSURE(!b.m.clipped);
        ENSURE(check_mesh(&b.m, w, 1) == 0);
        ter_pager_stats st = ter_pager_get_stats(pg);
        ENSURE(st.resident <= d.max_cells);
    }
    ter_pager_stats st = ter_pager_get_stats(pg);
    ENSURE(st.loads_done >= 9 && st.windows_built == 3 && st.loads_failed == 0);
    ENSURE(st.load_ms_ema > 0 && st.trigger_m >= 1000);
    mesh_free(&b);
    ter_pager_destroy(pg);
    ter_grid_free(&src);
    return 0;
}

static int test_worlds(void)
{
    ter_grid g;
    ter_error e;
    ENSURE(ter_world(&g, "flat", &e) == TER_OK);
    ENSURE_NEAR(ter_depth(&g, 10, 10), 100, 1e-4);
    ter_grid_free(&g);
    ENSURE(ter_world(&g, "terrain:/nonexistent.tif", &e) != TER_OK);
    ENSURE(strstr(e.msg, "/nonexistent.tif"));
    return 0;
}

/* Vertex normals morph with the levels as the heights do: each is the
 * normal of its blended depth gradient; where the morph is complete (the
 * band's outer edge) a fine vertex on a coarse post has exactly the coarse
 * level's normal there; and a small move of the observer changes no
 * normal by more than the morph's rate allows (nothing pops). */
static double grad_c(const ter_grid *g, long r, long c, long s, int axis)
{
    long r0 = r, r1 = r, c0 = c, c1 = c;
    if (axis == 0)
        r0 = r - s, r1 = r + s;
    else
        c0 = c - s, c1 = c + s;
    r0 = r0 < 0 ? 0 : r0 >= g->rows ? g->rows - 1 : r0;
    r1 = r1 < 0 ? 0 : r1 >= g->rows ? g->rows - 1 : r1;
    c0 = c0 < 0 ? 0 : c0 >= g->cols ? g->cols - 1 : c0;
    c1 = c1 < 0 ? 0 : c1 >= g->cols ? g->cols - 1 : c1;
    const double z0 = -g->elev[r0 * g->cols + c0], z1 = -g->elev[r1 * g->cols + c1];
    return (z1 - z0) / (2.0 * s * (axis == 0 ? g->dy : g->dx));
}

static int test_normals_morph(void)
{
    ter_grid g;
    ENSURE(synth(&g, 800, 50) == 0);
    ter_vtra_params p = {128, 4, 1, true, 0.3f};
    mesh_buf a, b;
    ENSURE(mesh_alloc(&a, &p) == 0 && mesh_alloc(&b, &p) == 0);
    const double x = -3000, y = 2000;
    ENSURE(ter_vtra_build(&g, &p, x, y, &a.m) == TER_OK);
    int coarse_checked = 0;
    for (size_t i = 0; i < a.m.vert_count; i++) {
        const ter_vertex *v = a.m.verts + i;
        const double gx = v->g0[0] + v->morph * (v->g1[0] - v->g0[0]);
        const double gy = v->g0[1] + v->morph * (v->g1[1] - v->g0[1]);
        const double l = sqrt(gx * gx + gy * gy + 1);
        ENSURE_NEAR(v->nx, gx / l, 1e-6);
        ENSURE_NEAR(v->ny, gy / l, 1e-6);
        ENSURE_NEAR(v->nz, -1 / l, 1e-6);
        const long s = (long)p.max_res << v->level;
        ENSURE_NEAR(v->g0[0], grad_c(&g, v->row, v->col, s, 0), 1e-5);
        if (v->level + 1 < p.levels && v->morph == 1.0f && v->row % (2 * s) == 0 &&
            v->col % (2 * s) == 0) {
            ENSURE_NEAR(v->nx * l, grad_c(&g, v->row, v->col, 2 * s, 0), 1e-4);
            ENSURE_NEAR(v->ny * l, grad_c(&g, v->row, v->col, 2 * s, 1), 1e-4);
            coarse_checked++;
        }
    }
    ENSURE(coarse_checked > 20);
    /* 2 m further: the same posts, normals moved only as far as the morph */
    ENSURE(ter_vtra_build(&g, &p, x + 2.0, y + 1.2, &b.m) == TER_OK);
    ENSURE(a.m.vert_count == b.m.vert_count);
    for (size_t i = 0; i < a.m.vert_count; i++) {
        const ter_vertex *u = a.m.verts + i, *v = b.m.verts + i;
        if (u->row != v->row || u->col != v->col)
            continue;
        const double dn = fabs(u->nx - v->nx) + fabs(u->ny - v->ny);
        const double span = fabs(u->g1[0] - u->g0[0]) + fabs(u->g1[1] - u->g0[1]);
        const double sm = (double)(p.max_res << u->level) * g.dy;
        const double dmax = span * (2.0 * 1.5 / sm) / (p.morph_band * a.m.r0) + 1e-5;
        ENSURE(dn <= dmax);
    }
    mesh_free(&a);
    mesh_free(&b);
    ter_grid_free(&g);
    return 0;
}

const test_case test_terrain_cases[] = {
    {"formula_table", test_formula_table},
    {"counts_every_cell", test_counts_every_cell},
    {"topology_random", test_topology_random},
    {"incremental_equals_full", test_incremental_equals_full},
    {"morph_continuous", test_morph_continuous},
    {"normals_morph", test_normals_morph},
    {"clipped_small_grid", test_clipped_small_grid},
    {"bad_params", test_bad_params},
    {"culling", test_culling},
    {"queries", test_queries},
    {"text_grid", test_text_grid},
    {"raw_and_ascii", test_raw_and_ascii},
    {"esri_ascii_integers", test_esri_ascii_integers},
    {"spikes_and_land", test_spikes_and_land},
    {"void_fill_matches_diffusion", test_void_fill_matches_diffusion},
    {"shared_data", test_shared_data},
    {"bay", test_bay},
    {"auto_resolution", test_auto_resolution},
    {"paging", test_paging},
    {"worlds", test_worlds},
    {NULL, NULL},
};
