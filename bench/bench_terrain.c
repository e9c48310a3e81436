/* SPDX-License-Identifier: MIT
 * auvsim bench terrain: the VTRA vertex-count table over the thesis's axes
 * (Fig 4.6: H 16..1024 x L 1..8, cells with a core of at least 4 posts,
 * r0 >= 4), the formula beside each count, culled counts, and full and
 * incremental build times (median of repeats, microseconds), on the
 * built-in bay (4097 x 4097 posts). Nothing here is asserted. */
#include "fio.h"
#include "bench.h"
#include "ter.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* CPU seconds of the calling thread (a frame's own work, without the time
 * it was preempted). */
static double thread_cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#define MAXREP 200

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile of n doubles (sorted in place). */
static double quantile(double *v, size_t n, double q)
{
    if (n == 0)
        return NAN;
    qsort(v, n, sizeof *v, cmp_dbl);
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return v[i < n ? i : n - 1];
}

static int alloc_mesh(ter_mesh *m, const ter_vtra_params *p)
{
    size_t nv, nt, nb;
    memset(m, 0, sizeof *m);
    if (ter_vtra_capacity(p, &nv, &nt, &nb) != TER_OK)
        return 1;
    m->verts = malloc(nv * sizeof *m->verts);
    m->index = malloc(3 * nt * sizeof *m->index);
    m->blocks = malloc(nb * sizeof *m->blocks);
    m->vert_cap = nv;
    m->tri_cap = nt;
    m->block_cap = nb;
    return !m->verts || !m->index || !m->blocks;
}

static void free_mesh(ter_mesh *m)
{
    free(m->verts);
    free(m->index);
    free(m->blocks);
}

/* G4: fly straight through the grid's centre at constant speed (`step`
 * posts per frame, heading 30 deg), morphing on. For every post that is a
 * vertex in two consecutive frames, its drawn z change; beside it, the
 * data's own change over one frame's travel at that post (bilinear depth
 * at the post and one step further along the track). Prints the 99.9th
 * percentile and the maximum of both. */
static void g4_flight(const char *name, const ter_grid *g, int H, int L, double step, int frames)
{
    ter_vtra_params p = {H, L, 1, true, 0.3f};
    ter_mesh m;
    size_t np = (size_t)g->rows * g->cols;
    float *prev = malloc(np * sizeof *prev);
    int *seen = malloc(np * sizeof *seen);
    size_t cap = (size_t)frames * (size_t)ter_vtra_formula(H, L, 1);
    double *dv = malloc(cap * sizeof *dv), *dd = malloc(cap * sizeof *dd);
    if (alloc_mesh(&m, &p) || !prev || !seen || !dv || !dd) {
        printf("# G4 %s: out of memory\n", name);
        free_mesh(&m); free(prev); free(seen); free(dv); free(dd);
        return;
    }
    for (size_t i = 0; i < np; i++)
        seen[i] = -2;
    const double hd = 30 * TER_DEG, sx = cos(hd) * step * g->dy, sy = sin(hd) * step * g->dx;
    double x = -0.5 * frames * sx, y = -0.5 * frames * sy;
    size_t n = 0;
    for (int f = 0; f < frames; f++) {
        if (f == 0)
            ter_vtra_build(g, &p, x, y, &m);
        else
            ter_vtra_update(&m, x, y, NULL);
        for (size_t i = 0; i < m.vert_count; i++) {
            const ter_vertex *v = m.verts + i;
            size_t k = (size_t)v->row * g->cols + v->col;
            if (seen[k] == f - 1 && n < cap) {
                double px = g->x0 + v->row * g->dy, py = g->y0 + v->col * g->dx;
                double a = ter_depth(g, px, py), b = ter_depth(g, px + sx, py + sy);
                dv[n] = fabs((double)v->z - prev[k]);
                dd[n] = isfinite(a) && isfinite(b) ? fabs(b - a) : 0;
                n++;
            }
            seen[k] = f;
            prev[k] = v->z;
        }
        x += sx;
        y += sy;
    }
    double v999 = quantile(dv, n, 0.999), vmax = n ? dv[n - 1] : 0;
    double d999 = quantile(dd, n, 0.999), dmax = n ? dd[n - 1] : 0;
    printf("# G4 %-34s H %4d L %d, %d frames at %.2f posts/frame, %zu vertex-frames: vertex dz "
           "p99.9 %.3f m (max %.3f), data's own per-step dz p99.9 %.3f m (max %.3f): %s\n",
           name, H, L, frames, step, n, v999, vmax, d999, dmax,
           v999 <= d999 ? "ok" : "OVER");
    free_mesh(&m); free(prev); free(seen); free(dv); free(dd);
}

static const char *data_dir(void)
{
    static const char *cand[] = {NULL, "../shared/data", "../../shared/data", "shared/data"};
    cand[0] = getenv("AUVSIM_DATA");
    for (size_t i = 0; i < sizeof cand / sizeof cand[0]; i++) {
        char path[1200];
        if (!cand[i])
            continue;
        snprintf(path, sizeof path, "%s/README.md", cand[i]);
        FILE *f = fopen(path, "r");
        if (f) {
            fclose(f);
            return cand[i];
        }
    }
    return NULL;
}

/* G9: a mosaic cut from the bay, loaded by the pager's thread from memory
 * (a copy plus normals per cell, as a fast cell cache would). */
typedef struct mosaic_src {
    const ter_grid *src;
    int r0, c0, n;
} mosaic_src;

static int load_cell_mem(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    const mosaic_src *ms = user;
    (void)err;
    if (ter_grid_create(out, ms->n, ms->n, ms->src->dx, ms->src->dy) != TER_OK)
        return 1;
    for (int r = 0; r < ms->n; r++)
        memcpy(out->elev + (long)r * ms->n,
               ms->src->elev + (long)(ms->r0 + ci * (ms->n - 1) + r) * ms->src->cols + ms->c0 +
                   cj * (ms->n - 1),
               sizeof(float) * (size_t)ms->n);
    ter_grid_finish(out, false);
    return 0;
}

/* Fly east across cell edges of a 4 x 4 mosaic of 257-post cells at
 * constant speed; per frame the terrain thread's work: ter_pager_update,
 * then ter_vtra_update on the current window (a full build when a new
 * window was swapped in, since the mesh is on a new grid). */
/* Returns the worst frame over the median (wall time) and sets *cpu_ratio to
 * the same for the thread's CPU time (preemption excluded); NAN on failure. */
static double g9_paging(const ter_grid *bay, int quick, double *cpu_ratio)
{
    *cpu_ratio = NAN;
    const int n = 257, cells = 4, N = cells * (n - 1) + 1;
    mosaic_src ms = {bay, (bay->rows - N) / 2, (bay->cols - N) / 2, n};
    double x0 = bay->x0 + ms.r0 * bay->dy, y0 = bay->y0 + ms.c0 * bay->dx;
    ter_vtra_params p = {256, 4, 1, true, 0.3f};
    ter_pager_desc d = {n, cells, cells, bay->dx, bay->dy, x0, y0, load_cell_mem, &ms, 18, 4000,
                        p.horizon * bay->dx};
    ter_error e;
    ter_pager *pg = ter_pager_create(&d, &e);
    ter_mesh m;
    if (!pg || alloc_mesh(&m, &p)) {
        printf("# G9: cannot create the pager: %s\n", pg ? "out of memory" : e.msg);
        if (pg)
            ter_pager_destroy(pg);
        return NAN;
    }
    const double step = 0.37 * bay->dx; /* m per frame, as the fast-flight column */
    const int frames = quick ? 300 : 1200;
    double x = x0 + 1.5 * (n - 1) * bay->dy, y = y0 + 1.6 * (n - 1) * bay->dx;
    ter_pager_update(pg, x, y, step * 60);
    ter_pager_wait(pg);
    unsigned gen = 0, g2;
    const ter_grid *w = ter_pager_window(pg, &gen);
    ter_vtra_build(w, &p, x, y, &m);
    double *ft = malloc(sizeof *ft * (size_t)frames), *fc = malloc(sizeof *fc * (size_t)frames);
    int swaps = 0;
    double swap_worst = 0;
    for (int f = 0; f < frames && ft && fc; f++) {
        y += step;
        double a = bench_now(), ac = thread_cpu();
        ter_pager_update(pg, x, y, step * 60);
        const ter_grid *w2 = ter_pager_window(pg, &g2);
        int swapped = g2 != gen;
        if (swapped)
            ter_vtra_build(w2, &p, x, y, &m);
        else
            ter_vtra_update(&m, x, y, NULL);
        ft[f] = (bench_now() - a) * 1e6;
        fc[f] = (thread_cpu() - ac) * 1e6;
        /* pace the frames (the loader runs between them, as in a real
         * frame loop); 2 ms, not 16.7, to keep the bench short */
        double next = a + 2e-3, left = next - bench_now();
        if (left > 0) {
            struct timespec ts = {0, (long)(left * 1e9)};
            nanosleep(&ts, NULL);
        }
        if (swapped) {
            swaps++;
            swap_worst = ft[f] > swap_worst ? ft[f] : swap_worst;
            gen = g2;
        }
    }
    ter_pager_stats st = ter_pager_get_stats(pg);
    int wi[3] = {-1, -1, -1};
    for (int f = 0; ft && f < frames; f++)
        for (int q = 0; q < 3; q++)
            if (wi[q] < 0 || ft[f] > ft[wi[q]]) {
                for (int r = 2; r > q; r--)
                    wi[r] = wi[r - 1];
                wi[q] = f;
                break;
            }
    if (ft && fc) {
        printf("# G9 worst frames (wall): #%d %.1f us, #%d %.1f us, #%d %.1f us; their thread CPU "
               "time %.1f, %.1f, %.1f us\n", wi[0], ft[wi[0]], wi[1], ft[wi[1]], wi[2], ft[wi[2]],
               fc[wi[0]], fc[wi[1]], fc[wi[2]]);
        double cmed = quantile(fc, (size_t)frames, 0.5), cmax = fc[frames - 1];
        *cpu_ratio = cmax / cmed;
        printf("# G9 frame CPU time (the work itself, preemption excluded): median %.1f us, worst "
               "%.1f us (%.1fx median)\n", cmed, cmax, cmax / cmed);
    }
    double ratio = NAN;
    if (ft && fc) {
        double med = quantile(ft, (size_t)frames, 0.5), p99 = quantile(ft, (size_t)frames, 0.99);
        ratio = ft[frames - 1] / med;
        double worst = ft[frames - 1];
        printf("# G9 paging: 4 x 4 mosaic of %d-post cells cut from the bay, H %d L %d, %d frames "
               "2 ms apart, east at 0.37 posts/frame, %d window swaps (%d cells loaded): frame median %.1f us, "
               "p99 %.1f us, worst %.1f us (%.1fx median; worst swap frame %.1f us); target "
               "worst <= 2x median\n",
               n, p.horizon, p.levels, frames, swaps, st.loads_done, med, p99, worst,
               worst / med, swap_worst);
    }
    free(ft);
    free(fc);
    free_mesh(&m);
    ter_pager_destroy(pg);
    return ratio;
}

int bench_terrain(const bench_opts *o)
{
    bench_print_header(o, "terrain: VTRA vertex counts and build times (auvsim bench terrain)");
    ter_grid g;
    ter_bay_desc bd = ter_bay_default();
    double t0 = bench_now();
    if (ter_bay_generate(&g, &bd) != TER_OK) {
        fprintf(stderr, "bench terrain: cannot generate the bay (out of memory?)\n");
        return 1;
    }
    double tgen = bench_now() - t0;
    printf("# world: bay, %d x %d posts at %.0f m, generated in %.3f s (normals included)\n",
           g.cols, g.rows, g.dx, tgen);
    printf("# cull: heading 30 deg, fov 90 deg, sector clip + block frustum (camera 50 m above "
           "the floor, pitch -10 deg, vfov 60 deg)\n");
    printf("# incr: observer moves 0.37 post north and 0.23 post east per frame (fast flight); "
           "full: a whole rebuild\n");
    FILE *csv = NULL;
    fio_file csv_out = {0}; /* renamed into place when the benchmark finished */
    if (o->csv_path) {
        csv = fio_open(&csv_out, o->csv_path) == 0 ? csv_out.f : NULL;
        if (!csv) {
            fprintf(stderr, "%s: cannot write\n", o->csv_path);
            ter_grid_free(&g);
            return 1;
        }
        fprintf(csv, "horizon,levels,max_res,r0,vertices,formula,seam,triangles,culled_vertices,"
                     "removed_sector,removed_frustum,full_us,incr_us,cruise_us\n");
    }
    printf("# cruise: observer moves 2 m/s at 60 Hz (0.033 m per frame)\n");
    printf("# timings: medians of interleaved rounds (full build, fast-flight update from it, "
           "cruise update from that; again)\n");
    printf("%5s %2s %4s %9s %9s %5s %9s %9s %7s %9s %9s %9s\n", "H", "L", "r0", "vertices",
           "formula", "seam", "triangles", "culled", "culled%", "full_us", "incr_us", "cruise_us");
    double *tf = malloc(sizeof *tf * MAXREP), *ti = malloc(sizeof *ti * MAXREP);
    double *tc = malloc(sizeof *tc * MAXREP);
    int rc = !tf || !ti || !tc;
    if (rc)
        fprintf(stderr, "bench terrain: out of memory\n");
    const int hmax = o->quick ? 256 : 1024;
    for (int H = 16; H <= hmax && rc == 0; H *= 2)
        for (int L = 1; L <= 8; L++) {
            int r0 = H >> (L - 1);
            if (r0 < 4)
                break;
            ter_vtra_params p = {H, L, 1, true, 0.3f};
            size_t nv, nt, nb;
            ter_vtra_capacity(&p, &nv, &nt, &nb);
            ter_mesh m;
            memset(&m, 0, sizeof m);
            m.verts = malloc(nv * sizeof *m.verts);
            m.index = malloc(3 * nt * sizeof *m.index);
            m.blocks = malloc(nb * sizeof *m.blocks);
            uint32_t *vis = malloc(3 * nt * sizeof *vis);
            m.vert_cap = nv;
            m.tri_cap = nt;
            m.block_cap = nb;
            if (!m.verts || !m.index || !m.blocks || !vis) {
                fprintf(stderr, "bench terrain: out of memory at H %d L %d\n", H, L);
                rc = 1;
                free(m.verts); free(m.index); free(m.blocks); free(vis);
                break;
            }
            /* Repeats: enough for about 0.1 s per cell, at least 3, in
             * interleaved rounds (a full build, an incremental update at
             * fast flight from it, one at cruise from that; again a little
             * further on), so that the three columns see the same machine. */
            double x = 1000, y = -2000;
            double a = bench_now();
            ter_vtra_build(&g, &p, x, y, &m);
            double one = bench_now() - a;
            int reps = (int)(0.1 / (one > 1e-7 ? one : 1e-7));
            reps = reps < 3 ? 3 : (reps > (o->quick ? 10 : MAXREP) ? (o->quick ? 10 : MAXREP) : reps);
            for (int r = 0; r < reps; r++) {
                a = bench_now();
                ter_vtra_build(&g, &p, x, y, &m);
                tf[r] = (bench_now() - a) * 1e6;
                x += 0.37 * g.dy;
                y += 0.23 * g.dx;
                a = bench_now();
                ter_vtra_update(&m, x, y, NULL);
                ti[r] = (bench_now() - a) * 1e6;
                x += 2.0 / 60; /* a cruising AUV: 2 m/s at 60 Hz */
                a = bench_now();
                ter_vtra_update(&m, x, y, NULL);
                tc[r] = (bench_now() - a) * 1e6;
            }
            double full = bench_median(tf, reps), incr = bench_median(ti, reps);
            double cruise = bench_median(tc, reps);
            long f = ter_vtra_formula(H, L, 1);
            double fz = ter_depth(&g, x, y) - 50;
            ter_frustum fr = {x, y, fz, 30 * TER_DEG, -10 * TER_DEG, 90 * TER_DEG, 60 * TER_DEG, 1e12};
            ter_cull_stats st;
            ter_cull(&m, true, 30 * TER_DEG, 90 * TER_DEG, &fr, vis, nt, &st);
            printf("%5d %2d %4d %9zu %9ld %5ld %9zu %9zu %6.1f%% %9.1f %9.1f %9.1f\n", H, L, r0,
                   m.vert_count, f, (long)m.vert_count - f, m.tri_count, st.verts_out,
                   100.0 * st.verts_out / m.vert_count, full, incr, cruise);
            if (csv)
                fprintf(csv, "%d,%d,1,%d,%zu,%ld,%ld,%zu,%zu,%zu,%zu,%.2f,%.2f,%.2f\n", H, L, r0,
                        m.vert_count, f, (long)m.vert_count - f, m.tri_count, st.verts_out,
                        st.verts_removed_sector, st.verts_removed_frustum, full, incr, cruise);
            if (H == 512 && L == 5)
                printf("# G5: H 512 L 5 full %.1f us (target < 500), incremental %.1f us at "
                       "fast flight, %.1f us cruising (target < 100)\n", full, incr, cruise);
            free(m.verts);
            free(m.index);
            free(m.blocks);
            free(vis);
        }
    if (rc == 0) {
        /* G4 popping: the bay, then the real grids when present */
        g4_flight("bay (built in)", &g, 512, 5, 0.37, o->quick ? 100 : 400);
        const char *dd = data_dir();
        static const char *files[] = {"monterey_bay_ncei13_540x540.tif", "n33_w116_3arc_v2.dt1"};
        for (size_t i = 0; dd && !o->quick && i < sizeof files / sizeof files[0]; i++) {
            char path[1400];
            snprintf(path, sizeof path, "%s/%s", dd, files[i]);
            ter_grid rg;
            ter_error e;
            if (ter_load(&rg, path, &e) != TER_OK) {
                printf("# G4 %s: not loaded (%s)\n", files[i], e.msg);
                continue;
            }
            g4_flight(files[i], &rg, 128, 4, 0.37, 400);
            ter_grid_free(&rg);
        }
        if (!dd)
            printf("# G4: shared/data not found (set AUVSIM_DATA), real grids skipped\n");
        /* G9's figure is a ratio (the worst frame to the median of the same
         * frames): the whole flight in rounds, the median of the rounds'
         * ratios with their spread. */
        const int g9_rounds = o->quick ? 1 : 3;
        double g9[BENCH_MAX_ROUNDS], g9c[BENCH_MAX_ROUNDS];
        int g9_n = 0;
        for (int r = 0; r < g9_rounds; r++) {
            double qc;
            const double q = g9_paging(&g, o->quick, &qc);
            if (isfinite(q) && isfinite(qc)) {
                g9[g9_n] = q;
                g9c[g9_n++] = qc;
            }
        }
        if (g9_n > 0) {
            const bench_spread sp = bench_spread_of(g9, g9_n), sc = bench_spread_of(g9c, g9_n);
            printf("# G9 over %d rounds: worst frame %.1fx the median in wall time (median of the "
                   "rounds; least %.1fx, most %.1fx), %.1fx in CPU time (least %.1fx, most "
                   "%.1fx); target <= 2x\n",
                   g9_n, sp.median, sp.min, sp.max, sc.median, sc.min, sc.max);
        }
    }
    if (o->quick)
        printf("# quick: H <= 256 only, at most 10 repeats\n");
    free(tf);
    free(ti);
    free(tc);
    if (csv && fio_commit(&csv_out) != 0) {
        perror(o->csv_path);
        rc = 1;
    }
    ter_grid_free(&g);
    return rc;
}
