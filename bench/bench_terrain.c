/* SPDX-License-Identifier: MIT
 * auvsim bench terrain: the VTRA vertex-count table over the thesis's axes
 * (Fig 4.6: H 16..1024 x L 1..8, cells with a core of at least 4 posts,
 * r0 >= 4), the formula beside each count, culled counts, and full and
 * incremental build times (median of repeats, microseconds), on the
 * built-in bay (4097 x 4097 posts). Nothing here is asserted. */
#include "bench.h"
#include "ter.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXREP 200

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
    if (o->csv_path) {
        csv = fopen(o->csv_path, "w");
        if (!csv) {
            fprintf(stderr, "%s: cannot write\n", o->csv_path);
            ter_grid_free(&g);
            return 1;
        }
        fprintf(csv, "horizon,levels,max_res,r0,vertices,formula,seam,triangles,culled_vertices,"
                     "removed_sector,removed_frustum,full_us,incr_us,cruise_us\n");
    }
    printf("# cruise: observer moves 2 m/s at 60 Hz (0.033 m per frame)\n");
    printf("%5s %2s %4s %9s %9s %5s %9s %9s %7s %9s %9s %9s\n", "H", "L", "r0", "vertices",
           "formula", "seam", "triangles", "culled", "culled%", "full_us", "incr_us", "cruise_us");
    double *tf = malloc(sizeof *tf * MAXREP), *ti = malloc(sizeof *ti * MAXREP);
    int rc = 0;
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
            /* repeats: enough for about 0.1 s per cell, at least 3 */
            double x = 1000, y = -2000;
            double a = bench_now();
            ter_vtra_build(&g, &p, x, y, &m);
            double one = bench_now() - a;
            int reps = (int)(0.1 / (one > 1e-7 ? one : 1e-7));
            reps = reps < 3 ? 3 : (reps > (o->quick ? 10 : MAXREP) ? (o->quick ? 10 : MAXREP) : reps);
            for (int r = 0; r < reps; r++) {
                a = bench_now();
                ter_vtra_build(&g, &p, x + r * 0.1, y, &m);
                tf[r] = (bench_now() - a) * 1e6;
            }
            ter_vtra_build(&g, &p, x, y, &m);
            for (int r = 0; r < reps; r++) {
                x += 0.37 * g.dy;
                y += 0.23 * g.dx;
                a = bench_now();
                ter_vtra_update(&m, x, y, NULL);
                ti[r] = (bench_now() - a) * 1e6;
            }
            /* a cruising AUV: 2 m/s at 60 Hz */
            double *ts = tf; /* reuse: full times already reduced below */
            double full = bench_median(tf, reps), incr = bench_median(ti, reps);
            for (int r = 0; r < reps; r++) {
                x += 2.0 / 60;
                a = bench_now();
                ter_vtra_update(&m, x, y, NULL);
                ts[r] = (bench_now() - a) * 1e6;
            }
            double cruise = bench_median(ts, reps);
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
    if (o->quick)
        printf("# quick: H <= 256 only, at most 10 repeats\n");
    free(tf);
    free(ti);
    if (csv)
        fclose(csv);
    ter_grid_free(&g);
    return rc;
}
