/* SPDX-License-Identifier: MIT
 * G9, paging without a hitch (issue 17): a flight across many cells of a
 * mosaic cut from the bay, each cell loaded by the pager's thread, with the
 * terrain thread's work per frame timed: ter_pager_update, then the mesh
 * brought to the observer, through the window swaps. Two ways across a
 * swap, flown in alternate rounds of the same run so that they see the
 * same machine: "rebase" (ter_vtra_rebase: the mesh carried onto the new
 * window incrementally, on a frame ter_vtra_swap_now picks: the finished
 * window held back, at most TER_SWAP_HOLD frames, for one on which at most
 * half the levels move and the loader is idle; what the engine does) and
 * "full" (the window swapped in at once and a full build on it, the engine
 * before). `auvsim bench paging` prints the
 * summary and the frame-time trace around every swap; --csv writes every
 * frame. `auvsim bench terrain` prints the same summary (one round each).
 * The figures follow bench/README.md's method: the two ways interleaved
 * round by round (7 rounds), each round's ratio from its own flight, the
 * median of the rounds; frames during which the frame thread waited for a
 * CPU (its run delay) are left out, and a round with too few undisturbed
 * frames is left out of the median (the `# ratio` lines, for
 * bench/repeat.sh). */
#define _GNU_SOURCE
#include "bench.h"
#include "fio.h"
#include "ter.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* The run delay (s) of the calling thread so far: the time it was runnable
 * but waited for a CPU (the kernel's schedstat), or -1 where it cannot be
 * read. Read around every frame, outside its timing: a frame during which
 * the frame thread waited more than G9_WAIT_TOL of its wall time was
 * disturbed by another process (its CPU time then carries the other's
 * cache misses too) and is left out. The tolerance is wider than the
 * chunked benches' BENCH_CHUNK_TOL (1 %): a frame of 0.1-0.3 ms often
 * waits 4-20 us at the pager's lock and its loader's wake-up, which is part
 * of its cost; another process's slice is 0.1-5 ms. */
#define G9_WAIT_TOL 0.1
static double own_delay_s(void)
{
    FILE *f = fopen("/proc/thread-self/schedstat", "r");
    if (!f)
        return -1;
    unsigned long long run = 0, delay = 0;
    int ok = fscanf(f, "%llu %llu", &run, &delay) == 2;
    fclose(f);
    return ok ? (double)delay * 1e-9 : -1;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quant(const double *v, int n, double q)
{
    double *s = malloc(sizeof *s * (size_t)n);
    if (!s || n == 0) {
        free(s);
        return NAN;
    }
    memcpy(s, v, sizeof *s * (size_t)n);
    qsort(s, (size_t)n, sizeof *s, cmp_d);
    double r = s[(int)fmin(n - 1, floor(q * (n - 1) + 0.5))];
    free(s);
    return r;
}

/* The cells: copies of the bay's posts, normals and flags, as the world
 * `bay` serves them. */
typedef struct g9_src {
    const ter_grid *bay;
    int r0, c0, n;
} g9_src;

static int g9_load(void *user, int ci, int cj, ter_grid *out, ter_error *err)
{
    const g9_src *s = user;
    (void)err;
    if (ter_grid_create(out, s->n, s->n, s->bay->dx, s->bay->dy) != TER_OK)
        return 1;
    for (int r = 0; r < s->n; r++) {
        long i = (long)(s->r0 + ci * (s->n - 1) + r) * s->bay->cols + s->c0 + cj * (s->n - 1);
        long o = (long)r * s->n;
        memcpy(out->elev + o, s->bay->elev + i, sizeof(float) * (size_t)s->n);
        memcpy(out->nrm + 2 * o, s->bay->nrm + 2 * i, sizeof(int16_t) * 2 * (size_t)s->n);
        memcpy(out->flags + o, s->bay->flags + i, (size_t)s->n);
    }
    out->emin = s->bay->emin;
    out->emax = s->bay->emax;
    return 0;
}

/* A flight: cells of n posts, cells x cells of them cut from the bay's
 * centre, `frames` frames at `step` posts a frame on each axis. */
typedef struct g9_conf {
    int n, cells, frames;
    double step;
} g9_conf;

typedef struct g9_frame {
    double wall_us, cpu_us;
    int swap, disturbed;
} g9_frame;

/* The figures are over the undisturbed frames (see own_delay_s); where
 * fewer than half the frames, or none of the swap frames, are undisturbed,
 * over all of them, and the flight is `loaded`. */
typedef struct g9_result {
    int frames, swaps, late, loads, held; /* held: frames a finished window waited */
    int disturbed, swaps_disturbed, loaded;
    double med, p99, worst, swap_worst;         /* wall, us */
    double cmed, cworst, cswap_worst;           /* thread CPU, us */
    double cp95;                                /* thread CPU, us: the frames without a swap */
} g9_result;

/* One flight; rebase selects the way across a swap. */
static int g9_fly(const ter_grid *bay, const g9_conf *cf, int rebase, g9_frame *fr,
                  g9_result *res)
{
    const int G9_N = cf->n, G9_CELLS = cf->cells;
    const int N = G9_CELLS * (G9_N - 1) + 1;
    if (bay->rows < N || bay->cols < N)
        return 1;
    g9_src s = {bay, (bay->rows - N) / 2, (bay->cols - N) / 2, G9_N};
    const double x0 = bay->x0 + s.r0 * bay->dy, y0 = bay->y0 + s.c0 * bay->dx;
    ter_vtra_params p = {256, 4, 1, true, 0.3f};
    ter_pager_desc d = {G9_N, G9_CELLS, G9_CELLS, bay->dx, bay->dy, x0, y0, g9_load, &s, 18,
                        4000, p.horizon * bay->dx, 0, 0};
    ter_error e;
    ter_pager *pg = ter_pager_create(&d, &e);
    size_t nv, nt, nb;
    ter_vtra_capacity(&p, &nv, &nt, &nb);
    ter_mesh m;
    memset(&m, 0, sizeof m);
    m.verts = malloc(nv * sizeof *m.verts);
    m.index = malloc(nt * 3 * sizeof *m.index);
    m.blocks = malloc(nb * sizeof *m.blocks);
    m.vert_cap = nv;
    m.tri_cap = nt;
    m.block_cap = nb;
    int rc = !pg || !m.verts || !m.index || !m.blocks;
    const int frames = res->frames;
    /* north-east across the mosaic */
    const double step = cf->step * bay->dx, cw = (G9_N - 1) * bay->dx;
    double x = x0 + 1.2 * cw, y = y0 + 1.3 * cw;
    unsigned gen = 0;
    const ter_grid *w = NULL;
    if (!rc) {
        ter_pager_update(pg, x, y, step * 500);
        ter_pager_wait(pg);
        w = ter_pager_window(pg, &gen);
        rc = !w || ter_vtra_build(w, &p, x, y, &m) != TER_OK;
    }
    res->swaps = res->late = res->held = 0;
    int held = 0;
    for (int f = 0; f < frames && !rc; f++) {
        x += step;
        y += step;
        const double d0 = own_delay_s();
        double a = bench_now(), ac = cpu_now();
        if (rebase) { /* the engine's way (eng_terrain.c): the swap on a light frame */
            ter_pager_update_held(pg, x, y, step * 500);
            int busy = 0;
            if (ter_pager_next_ready(pg, &busy)) {
                if (ter_vtra_swap_now(&m, x, y, held, busy)) {
                    ter_pager_take(pg);
                    held = 0;
                } else {
                    held++;
                    res->held++;
                }
            }
        } else {
            ter_pager_update(pg, x, y, step * 500);
        }
        unsigned g2;
        const ter_grid *w2 = ter_pager_window(pg, &g2);
        int swapped = g2 != gen;
        if (swapped && rebase) {
            long dr = lround((w2->x0 - w->x0) / bay->dy), dc = lround((w2->y0 - w->y0) / bay->dx);
            rc = ter_vtra_rebase(&m, w2, dr, dc, x, y, NULL) != TER_OK;
        } else if (swapped) {
            rc = ter_vtra_build(w2, &p, x, y, &m) != TER_OK;
        } else {
            rc = ter_vtra_update(&m, x, y, NULL) != TER_OK;
        }
        fr[f].wall_us = (bench_now() - a) * 1e6;
        fr[f].cpu_us = (cpu_now() - ac) * 1e6;
        fr[f].swap = swapped;
        const double d1 = own_delay_s();
        fr[f].disturbed = d0 >= 0 && d1 >= 0 && (d1 - d0) * 1e6 > G9_WAIT_TOL * fr[f].wall_us;
        res->swaps += swapped;
        w = w2;
        gen = g2;
        /* the observer outside the window's centre cell: the loader late */
        double fr_ = (x - w->x0) / bay->dy, fc = (y - w->y0) / bay->dx;
        res->late += fr_ < G9_N - 1 || fr_ > 2 * (G9_N - 1) || fc < G9_N - 1 || fc > 2 * (G9_N - 1);
        /* frames 2 ms apart: the loader runs between them, as in a frame
         * loop (16.7 ms would make the bench long) */
        double left = a + 2e-3 - bench_now();
        if (left > 0) {
            struct timespec ts = {0, (long)(left * 1e9)};
            nanosleep(&ts, NULL);
        }
    }
    if (pg)
        res->loads = ter_pager_get_stats(pg).loads_done;
    free(m.verts);
    free(m.index);
    free(m.blocks);
    ter_pager_destroy(pg);
    if (rc)
        return 1;
    double *v = malloc(sizeof *v * (size_t)frames), *c = malloc(sizeof *c * (size_t)frames);
    if (!v || !c) {
        free(v);
        free(c);
        return 1;
    }
    res->disturbed = res->swaps_disturbed = 0;
    for (int f = 0; f < frames; f++) {
        res->disturbed += fr[f].disturbed;
        res->swaps_disturbed += fr[f].disturbed && fr[f].swap;
    }
    /* undisturbed frames only, unless too few are */
    const int all = 2 * (frames - res->disturbed) < frames || res->swaps_disturbed == res->swaps;
    res->loaded = all;
    res->swap_worst = res->cswap_worst = 0;
    int nu = 0, ns = 0;
    for (int f = 0; f < frames; f++) {
        if (fr[f].disturbed && !all)
            continue;
        v[nu] = fr[f].wall_us;
        c[nu++] = fr[f].cpu_us;
        if (fr[f].swap) {
            res->swap_worst = fmax(res->swap_worst, fr[f].wall_us);
            res->cswap_worst = fmax(res->cswap_worst, fr[f].cpu_us);
        }
    }
    res->med = quant(v, nu, 0.5);
    res->p99 = quant(v, nu, 0.99);
    res->worst = quant(v, nu, 1.0);
    res->cmed = quant(c, nu, 0.5);
    res->cworst = quant(c, nu, 1.0);
    for (int f = 0; f < frames; f++)
        if (!fr[f].swap && (all || !fr[f].disturbed))
            v[ns++] = fr[f].cpu_us;
    res->cp95 = quant(v, ns, 0.95);
    free(v);
    free(c);
    return 0;
}

static void g9_print(const char *way, const g9_result *r)
{
    printf("%-7s %6d %5d %5d %5d %4d %5d %9.1f %9.1f %9.1f %9.1f %6.2f %9.1f %9.1f %6.2f %9.1f "
           "%6.2f %5d%s\n",
           way, r->frames, r->disturbed, r->swaps, r->swaps_disturbed, r->late, r->loads, r->med,
           r->p99, r->worst, r->swap_worst, r->swap_worst / r->med, r->cmed, r->cswap_worst,
           r->cswap_worst / r->cmed, r->cp95, r->cp95 / r->cmed, r->held, r->loaded ? " !" : "");
}

static void g9_head(const g9_conf *cf)
{
    printf("# G9: %d x %d mosaic of %d-post cells cut from the bay (each cell loaded by the "
           "pager's thread: a copy of posts, normals, flags), H 256 L 4, %d frames 2 ms apart, "
           "north-east at %.2f post per frame on each axis; per frame ter_pager_update plus the "
           "mesh: an incremental update, and at a window swap the way named (rebase: on the "
           "frame ter_vtra_swap_now picks, as the engine)\n",
           cf->cells, cf->cells, cf->n, cf->frames, cf->step);
    printf("# swap/med: the worst swap frame over the median frame; target <= 1.5 (wall and "
           "CPU); late: frames with the observer outside the window's centre cell\n");
    printf("# held: frames on which a finished window waited for a light frame (rebase: "
           "ter_vtra_swap_now, as the engine; full: swapped at once, the engine before)\n");
    printf("# cpu_p95: the 95th percentile of the frames without a swap (CPU), to show the "
           "spread a swap frame is measured against\n");
    printf("# dist, sw_d: frames and swap frames during which the frame thread waited for a CPU "
           "(its run delay over %.0f %% of the frame: another process took the core), left out "
           "of the figures; ! where too few were undisturbed (every frame used)\n",
           100 * G9_WAIT_TOL);
    printf("%-7s %6s %5s %5s %5s %4s %5s %9s %9s %9s %9s %6s %9s %9s %6s %9s %6s %5s\n", "way",
           "frames", "dist", "swaps", "sw_d", "late", "loads", "med_us", "p99_us", "worst_us",
           "swap_us", "swap/m", "cpu_med", "cpu_swap", "swap/m", "cpu_p95", "p95/m", "held");
}

/* Used by bench_terrain: one round of each way, the summary only. Returns
 * the rebase flight's worst swap frame over its median (wall), NAN on
 * failure. */
double bench_g9(const ter_grid *bay, int quick)
{
    /* the worlds' cells (WLD_CELL_POSTS), the whole bay */
    const g9_conf cf = {513, 8, quick ? 600 : 2400, 1.0};
    g9_frame *fr = malloc(sizeof *fr * (size_t)cf.frames);
    if (!fr)
        return NAN;
    g9_head(&cf);
    double ratio = NAN;
    for (int way = 1; way >= 0; way--) {
        g9_result r = {.frames = cf.frames};
        if (g9_fly(bay, &cf, way, fr, &r) != 0) {
            printf("# G9: the flight failed (out of memory?)\n");
            break;
        }
        g9_print(way ? "rebase" : "full", &r);
        if (way)
            ratio = r.swap_worst / r.med;
    }
    free(fr);
    return ratio;
}

int bench_paging(const bench_opts *o)
{
    bench_print_header(o, "paging (G9): window swaps during a flight across many cells");
    ter_grid bay;
    ter_bay_desc bd = ter_bay_default();
    if (ter_bay_generate(&bay, &bd) != TER_OK) {
        fprintf(stderr, "bench paging: cannot generate the bay (out of memory?)\n");
        return 1;
    }
    const int rounds = o->quick ? 1 : 7;
    /* the worlds' cells (WLD_CELL_POSTS = 513: the mesh never reaches a
     * window's edge, the rebase only shifts indices), then the tightest
     * window for H 256 (257-post cells: the vertices at the edges are made
     * again) */
    const g9_conf confs[2] = {{513, 8, o->quick ? 600 : 2400, 1.0},
                              {257, 8, o->quick ? 300 : 1200, 0.7}};
    const int fmax_ = confs[0].frames;
    g9_frame *fr[2] = {malloc(sizeof(g9_frame) * (size_t)fmax_),
                       malloc(sizeof(g9_frame) * (size_t)fmax_)};
    FILE *csv = NULL;
    fio_file out = {0};
    int rc = !fr[0] || !fr[1];
    if (!rc && o->csv_path) {
        csv = fio_open(&out, o->csv_path) == 0 ? out.f : NULL;
        if (!csv) {
            fprintf(stderr, "%s: cannot write\n", o->csv_path);
            rc = 1;
        } else {
            fprintf(csv, "cell_posts,round,way,frame,wall_us,cpu_us,swap,disturbed\n");
        }
    }
    for (int ci = 0; ci < 2 && !rc; ci++) {
        const g9_conf *cf = &confs[ci];
        const int frames = cf->frames;
        g9_head(cf);
        double ratio[2][8], cratio[2][8];
        unsigned char bad[2][8];
        for (int r = 0; r < rounds && !rc; r++)
            for (int way = 1; way >= 0 && !rc; way--) { /* alternate: rebase, full, rebase ... */
                g9_result res = {.frames = frames};
                rc = g9_fly(&bay, cf, way, fr[way], &res);
                if (rc) {
                    fprintf(stderr, "bench paging: the flight failed (out of memory?)\n");
                    break;
                }
                g9_print(way ? "rebase" : "full", &res);
                ratio[way][r] = res.swap_worst / res.med;
                cratio[way][r] = res.cswap_worst / res.cmed;
                bad[way][r] = (unsigned char)res.loaded;
                for (int f = 0; csv && f < frames; f++)
                    fprintf(csv, "%d,%d,%s,%d,%.1f,%.1f,%d,%d\n", cf->n, r,
                            way ? "rebase" : "full", f, fr[way][f].wall_us, fr[way][f].cpu_us,
                            fr[way][f].swap, fr[way][f].disturbed);
            }
        if (rc)
            break;
        for (int way = 1; way >= 0; way--) {
            const bench_ratio sw = bench_ratio_of(ratio[way], bad[way], rounds);
            const bench_ratio sc = bench_ratio_of(cratio[way], bad[way], rounds);
            printf("# G9 %d-post cells, %s: worst swap frame %.2fx the median in wall time "
                   "(median of %d/%d rounds; least %.2fx, most %.2fx), %.2fx in CPU time (least "
                   "%.2fx, most %.2fx); target <= 1.5x%s\n",
                   cf->n, way ? "rebase" : "full", sw.s.median, sw.s.n, rounds, sw.s.min,
                   sw.s.max, sc.s.median, sc.s.min, sc.s.max,
                   sw.all_used ? " (loaded: every round used)" : "");
            if (!way) /* the engine before: the comparison, not the figure */
                continue;
            char key[64];
            snprintf(key, sizeof key, "G9_%d_rebase_swap/median_wall", cf->n);
            bench_ratio_line(stdout, key, &sw);
            snprintf(key, sizeof key, "G9_%d_rebase_swap/median_cpu", cf->n);
            bench_ratio_line(stdout, key, &sc);
        }
        /* the trace: the last round's frames around each swap */
        printf("# trace (%d-post cells, last round): frame, wall us and CPU us of the frames "
               "around each swap (* the swap frame, d a disturbed frame), rebase | full\n",
               cf->n);
        printf("%6s %10s %10s | %10s %10s\n", "frame", "rb_wall", "rb_cpu", "full_wall",
               "full_cpu");
        for (int f = 0; f < frames; f++) {
            int near = 0;
            for (int k = -2; k <= 2; k++)
                if (f + k >= 0 && f + k < frames && (fr[1][f + k].swap || fr[0][f + k].swap))
                    near = 1;
            if (near)
                printf("%5d%c %10.1f %10.1f%c| %9.1f%c %10.1f%c\n", f, fr[1][f].swap ? '*' : ' ',
                       fr[1][f].wall_us, fr[1][f].cpu_us, fr[1][f].disturbed ? 'd' : ' ',
                       fr[0][f].wall_us, fr[0][f].swap ? '*' : ' ', fr[0][f].cpu_us,
                       fr[0][f].disturbed ? 'd' : ' ');
        }
    }
    if (csv && rc)
        fio_abort(&out);
    else if (csv && fio_commit(&out) != 0) {
        perror(o->csv_path);
        rc = 1;
    }
    free(fr[0]);
    free(fr[1]);
    ter_grid_free(&bay);
    return rc;
}
