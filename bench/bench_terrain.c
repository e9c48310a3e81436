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
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

/* Median of the clean values (bad[i] 0) of v[0..n-1], or of all where
 * use_all; v is not reordered. */
static double clean_median(const double *v, const unsigned char *bad, int n, bool use_all)
{
    double tmp[MAXREP];
    int k = 0;
    for (int i = 0; i < n; i++)
        if (use_all || !bad[i])
            tmp[k++] = v[i];
    return bench_median(tmp, k);
}

/* A cell's figures for bench/repeat.sh (G5's cell, H 512 L 5, and H 256
 * L 4, which --quick has too): the repeats cut into G5_ROUNDS
 * consecutive rounds, each round's median of its clean repeats (a round
 * with none clean: of all, and the round marked disturbed); the figure is
 * the median of the rounds with its spread. */
#define G5_ROUNDS 5
static void cell_lines(int H, int L, const double *tf, const double *ti, const double *tc,
                       const unsigned char *bad, int reps)
{
    const int nr = reps < G5_ROUNDS ? reps : G5_ROUNDS;
    double rf[G5_ROUNDS], ri[G5_ROUNDS], rcr[G5_ROUNDS];
    unsigned char rb[G5_ROUNDS];
    for (int k = 0; k < nr; k++) {
        const int lo = k * reps / nr, hi = (k + 1) * reps / nr;
        int clean = 0;
        for (int r = lo; r < hi; r++)
            clean += !bad[r];
        rb[k] = (unsigned char)(clean == 0);
        rf[k] = clean_median(tf + lo, bad + lo, hi - lo, clean == 0);
        ri[k] = clean_median(ti + lo, bad + lo, hi - lo, clean == 0);
        rcr[k] = clean_median(tc + lo, bad + lo, hi - lo, clean == 0);
    }
    const bench_ratio f = bench_ratio_of(rf, rb, nr), i = bench_ratio_of(ri, rb, nr);
    const bench_ratio c = bench_ratio_of(rcr, rb, nr);
    char key[80];
    snprintf(key, sizeof key, "terrain/%d/%d/full_us", H, L);
    bench_figure_line(stdout, key, &f);
    snprintf(key, sizeof key, "terrain/%d/%d/incr_us", H, L);
    bench_figure_line(stdout, key, &i);
    snprintf(key, sizeof key, "terrain/%d/%d/cruise_us", H, L);
    bench_figure_line(stdout, key, &c);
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
    printf("# timings: medians of interleaved repeats (full build, fast-flight update from it, "
           "cruise update from that; again), repeats in which this process waited for a core "
           "(run delay above 1 %% of the repeat) left out\n");
    printf("%5s %2s %4s %9s %9s %5s %9s %9s %7s %9s %9s %9s\n", "H", "L", "r0", "vertices",
           "formula", "seam", "triangles", "culled", "culled%", "full_us", "incr_us", "cruise_us");
    double *tf = malloc(sizeof *tf * MAXREP), *ti = malloc(sizeof *ti * MAXREP);
    double *tc = malloc(sizeof *tc * MAXREP);
    unsigned char *bad = malloc(MAXREP);
    long repeats = 0, left_out = 0;
    int rc = !tf || !ti || !tc || !bad;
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
            /* The count comes from the cell's size (a full build costs
             * about 15 ns a vertex here), not from a timing, so that two
             * runs time the same repeats at the same positions: an
             * update's cost depends on where the observer is. The cells
             * whose figures bench/repeat.sh compares get the full count
             * in --quick too. */
            double x = 1000, y = -2000;
            double a;
            ter_vtra_build(&g, &p, x, y, &m); /* warm-up */
            const bool lines = (H == 512 && L == 5) || (H == 256 && L == 4);
            const long fv = ter_vtra_formula(H, L, 1);
            const int cap = o->quick && !lines ? 10 : MAXREP;
            int reps = (int)(6.7e6 / (double)(fv > 1 ? fv : 1));
            reps = reps < 3 ? 3 : (reps > cap ? cap : reps);
            int clean = 0;
            for (int r = 0; r < reps; r++) {
                /* The run delay of this process's threads over the
                 * repeat, read outside its three timings: a repeat in
                 * which the thread waited for a core is left out. */
                bench_probe pr;
                bench_probe_start(&pr);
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
                bad[r] = (unsigned char)(bench_probe_wait(&pr) > BENCH_CHUNK_TOL);
                clean += !bad[r];
            }
            repeats += reps;
            left_out += reps - clean;
            const bool use_all = clean < (reps + 1) / 2;
            double full = clean_median(tf, bad, reps, use_all);
            double incr = clean_median(ti, bad, reps, use_all);
            double cruise = clean_median(tc, bad, reps, use_all);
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
            if (lines)
                cell_lines(H, L, tf, ti, tc, bad, reps);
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
        /* G9: the window swaps of a flight across many cells (bench_paging.c;
         * `auvsim bench paging` flies it in rounds and prints the trace) */
        const double g9 = bench_g9(&g, o->quick);
        if (isfinite(g9))
            printf("# G9: worst swap frame %.2fx the median (wall, one flight; target <= 1.5x; "
                   "`auvsim bench paging` for rounds and the frame-time trace)\n", g9);
    }
    printf("# %ld repeats, %ld left out (this process's threads waited for a core during them; "
           "a cell with fewer than half its repeats clean uses all)\n",
           repeats, left_out);
    if (o->quick)
        printf("# quick: H <= 256 only, at most 10 repeats\n");
    free(bad);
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
