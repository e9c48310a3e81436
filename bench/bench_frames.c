/* SPDX-License-Identifier: MIT
 * auvsim bench frames: the thesis's Fig 4.6 frame-rate table (Lewicz, NPS
 * 1990, IV.D "VTRA Benchmarking"), reproduced on today's GL stack and set
 * beside the 1990 figures.
 *
 * What is measured, and how:
 *   - The world is the built-in bay (4097 x 4097 posts at 75 m): no horizon
 *     up to 1024 posts is clipped by the grid's edge anywhere on the path.
 *   - The flight is a fixed, deterministic loop, indexed by frame (not by
 *     time), so every cell sees the same poses: a circle of 3 km radius
 *     through the world origin, 40 m deep, 7.5 m a frame (the core moves one
 *     post every 10 frames, so the incremental update is in every frame),
 *     nose 10 deg down with a slow +-3 deg pitch weave. Cockpit view, as the
 *     thesis measured, so no vehicle is drawn; the scene is the terrain
 *     alone (no pool, water surface or trail).
 *   - A VTRA frame is what the pilot does for a frame, done in series on one
 *     thread: ter_vtra_update to the new eye (morph on, ter_vtra_default),
 *     ter_cull when culling is on, ren_terrain_upload of the mesh, then
 *     ren_frame_begin / ren_draw_scene / ren_frame_end: render/'s own
 *     terrain drawing, the same code the window uses. The pilot overlaps the
 *     mesh work with drawing on its terrain thread; here it is counted in
 *     full, so the figures are a lower bound of the pilot's.
 *   - Frame time: CLOCK_MONOTONIC from before the mesh update to after
 *     glFinish (ren_frame_end waits on the headless backend; ren_finish
 *     waits on a window too), so the GPU's work is inside every frame.
 *   - Each cell runs three series frame by frame in turn, on the same path
 *     index: VTRA with culling off, the static ceiling (below), VTRA with
 *     culling on. A warm-up (3 frames each or 0.25 s a series, whichever
 *     first), then until 1 s a series has passed (at least 8 frames) or 600
 *     frames; the median gives fps, with the 5th and 95th percentile frame
 *     times. Interleaving makes the ceiling ratio immune to the load of the
 *     rest of the machine, which moves whole cells by +-50 % here.
 *   - The full table runs twice (rounds minutes apart); each cell reports
 *     its faster round (the minimum over repeats, as bench/'s others do).
 *   - The ceiling: the same cell's mesh built once at the path's start,
 *     uploaded once (into a second headless context, so both meshes stay
 *     on the GPU) and drawn repeatedly with no VTRA work, the eye held at
 *     the start looking the way the path looks: the raw speed of the GL
 *     stack for the same triangles. Its L = 1 row is the brute-force full
 *     grid (the whole 2H x 2H square at full resolution). Without a second
 *     context (the SDL fallback) the ceiling runs after the VTRA frames.
 *   - Auto-resolution: terrain/'s controller (ter_auto_step, 60 fps target)
 *     with the horizon held, starting from one level, fed the measured frame
 *     times; the level count it settles on per horizon.
 *
 * Nothing here is asserted; the targets (the diagonal at 60 fps or more,
 * VTRA at 80 % of the ceiling) are reported. */
#include "fio.h"
#include "bench.h"

#include "ren.h"
#include "ter.h"
#include "ui_platform.h"

#include <cairo.h>
#include <malloc.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <dirent.h>
#include <errno.h>
#include <unistd.h>

/* Lewicz 1990, Figure 4.6 "VTRA Performance Figures": frames per second of
 * the NPS AUV Simulator on a Silicon Graphics IRIS 4D/240VGX in single
 * processor mode, cockpit view, culling off, maximum resolution 1. Rows are
 * horizons 16, 32, ... 1024 posts, columns 1..8 resolution levels; 0 where
 * the thesis has no figure (the finest square under 4 posts wide). */
static const double thesis_fps[7][8] = {
    {19.1, 19.6, 23.5, 0, 0, 0, 0, 0},
    {11.1, 15.2, 19.6, 23.5, 0, 0, 0, 0},
    {3.8, 6.7, 11.5, 17.0, 19.6, 0, 0, 0},
    {1.6, 2.8, 5.6, 11.1, 17.1, 21.0, 0, 0},
    {1.0, 1.2, 2.3, 5.5, 10.1, 15.1, 17.0, 0},
    {0.6, 0.8, 1.1, 2.5, 5.2, 9.1, 14.2, 16.1},
    {0.2, 0.3, 0.6, 1.1, 2.3, 4.9, 8.9, 10.1},
};

#define NH 7          /* horizons 16 .. 1024 */
#define NL 8          /* levels 1 .. 8 */
#define FRAME_CAP 600 /* measured frames per cell, at most */
/* Frames per series (issue 15, session 6): a fixed count per cell, about
 * this many ms of frames, at least 8; see frames_for. */
#define TABLE_SERIES_MS 250.0
#define TABLE_FRAMES 40
#define FX_SERIES_MS 600.0
#define FX_FRAMES 48
/* The diagonal's rounds (the fps figures and the brute-force speed-ups):
 * DIAG_ROUNDS short rounds spread over the run, each drawing the diagonal
 * cell and the brute-force grid frame by frame in turn. */
#define DIAG_ROUNDS 9
/* A round during which other processes used more than this share of a
 * core was disturbed (llvmpipe's threads want both cores). */
#define FRAMES_OTHERS_LIMIT 0.10
/* Frames over this many times frame_cost_guess_ms: a machine too busy to
 * draw the fixed frame count in a sensible time (run_interleaved). */
#define FRAMES_SLOW_CAP 4.0
#define DIAG_SERIES_MS 900.0
#define DIAG_FRAMES 24
#define PATH_FRAMES 2513 /* one lap: 2 pi 3000 m / 7.5 m */
#define TARGET_FPS 60.0
#define CEILING_FRACTION 0.8

static int horizon_of(int hi) { return 16 << hi; }

/* The thesis's rule: the finest square at least 4 posts wide,
 * r0 = H / 2^(L-1) >= 4. */
static bool cell_allowed(int hi, int L) { return L >= 1 && L <= NL && (horizon_of(hi) >> (L - 1)) >= 4; }

/* ------------------------------------------------------------ the path */

typedef struct pose {
    double x, y, z;       /* eye, world (x north, y east, z depth) */
    double heading, pitch; /* rad */
} pose;

static pose flight[PATH_FRAMES];

static void path_make(void)
{
    const double R = 3000.0, step = 7.5;
    for (int i = 0; i < PATH_FRAMES; i++) {
        double a = step * i / R; /* angle round the circle, centre 3 km west */
        pose *p = &flight[i];
        /* centre (0, -R): start at the origin heading north, turning left */
        p->x = R * sin(a);
        p->y = -R + R * cos(a);
        p->z = 40.0;
        p->heading = -a;
        p->pitch = (-10.0 + 3.0 * sin(2 * TER_PI * i / 150.0)) * TER_DEG;
    }
}

/* The body's H-matrix for a pose (column-major, world = H body): body x
 * forward, y starboard, z down. */
static void pose_hmatrix(const pose *p, double H[16])
{
    double ch = cos(p->heading), sh = sin(p->heading), cp = cos(p->pitch), sp = sin(p->pitch);
    memset(H, 0, 16 * sizeof *H);
    H[0] = ch * cp, H[1] = sh * cp, H[2] = -sp;  /* body x */
    H[4] = -sh, H[5] = ch, H[6] = 0;             /* body y */
    H[8] = ch * sp, H[9] = sh * sp, H[10] = cp;  /* body z */
    H[12] = p->x, H[13] = p->y, H[14] = p->z;
    H[15] = 1;
}

/* ------------------------------------------------------------ results */

typedef struct cell {
    bool done;
    int horizon, levels, culling;
    long formula;             /* r0^2 (3L + 1) */
    double verts, tris;       /* per frame (mean over the measured frames) */
    double fps, p5_ms, p95_ms;
    double cpu_ms, upload_ms, draw_ms; /* medians: mesh update (+ cull), upload, draw + finish */
    int frames;
    /* Issue 15: frames whose threads waited for a core (run delay above
     * BENCH_CHUNK_TOL of the frame) are left out of the medians; clean is
     * how many were kept, disturbed set where fewer than half were clean
     * (then every frame counts). proc_cpu_ms: the median CPU time of the
     * whole process (llvmpipe's threads too) per frame. */
    int clean;
    bool disturbed;
    double proc_cpu_ms;
    double wait; /* the median frame's run delay, a share of the frame (in cores) */
    double others; /* other processes' share of a core over the series' frames */
    /* auto-resolution only */
    int changes;
    double settle_s;
} cell;

/* A table of cells, rows horizons, columns levels. */
typedef struct table {
    cell c[NH][NL];
} table;

/* Every round's fps of each cell's VTRA (culling off) and ceiling series,
 * for the figures that are ratios of the two: the fraction of the ceiling
 * (both series interleaved frame by frame in one round) and the diagonal's
 * speed-up over the brute-force grid (seconds apart in one round). Each
 * figure is the median of its rounds' ratios, with their spread. */
typedef struct rounds_rec {
    double vt[NH][NL][BENCH_MAX_ROUNDS], st[NH][NL][BENCH_MAX_ROUNDS];
    unsigned char bad[NH][NL][BENCH_MAX_ROUNDS]; /* a series of the round was disturbed */
    int n[NH][NL];
} rounds_rec;

/* The diagonal's rounds (issue 15, session 6): in each, the diagonal cell
 * H = 16 x 2^(L-1) (VTRA, culling off) and the brute-force grid of the
 * same horizon (the whole 2H x 2H square, uploaded once, the ceiling's
 * L = 1) drawn frame by frame in turn on the same path positions; a fixed
 * frame count per horizon. fps and the speed-up are per round, bad where a
 * side had fewer than half its frames undisturbed. The rounds are spread
 * over the run (a third after each round of the table), so the median fps
 * is not one minute's speed of the machine. */
typedef struct diag_rec {
    double fps[NH][BENCH_MAX_ROUNDS], bf[NH][BENCH_MAX_ROUNDS];
    double speedup[NH][BENCH_MAX_ROUNDS], pcpu[NH][BENCH_MAX_ROUNDS];
    unsigned char bad[NH][BENCH_MAX_ROUNDS];
    double wait[NH][BENCH_MAX_ROUNDS]; /* the median frame's run delay share, both series */
    double others[NH][BENCH_MAX_ROUNDS]; /* other processes' share of a core in the round */
    int n[NH];
    int frames[NH], clean_frames[NH], all_frames[NH]; /* frames per series; undisturbed over all */
    cell bf_cell[NH], vt_cell[NH]; /* the two series of the last round (vertices, triangles) */
} diag_rec;

/* The ceiling fraction of cell (hi, L - 1) over the rounds (the rounds with
 * a disturbed series left out where 3 or more are clean). */
static bench_ratio ceiling_fraction(const rounds_rec *rr, int hi, int l)
{
    double f[BENCH_MAX_ROUNDS];
    for (int r = 0; r < rr->n[hi][l]; r++)
        f[r] = rr->vt[hi][l][r] / rr->st[hi][l][r];
    return bench_ratio_of(f, rr->bad[hi][l], rr->n[hi][l]);
}

/* The diagonal cell's speed-up over the brute-force grid of horizon hi,
 * and its fps, over the diagonal's rounds. */
static bench_ratio brute_speedup(const diag_rec *d, int hi)
{
    return bench_ratio_of(d->speedup[hi], d->bad[hi], d->n[hi]);
}

static bench_ratio diag_fps(const diag_rec *d, int hi)
{
    return bench_ratio_of(d->fps[hi], d->bad[hi], d->n[hi]);
}

/* For bench/repeat.sh: every cell's fraction of the ceiling (a ratio of
 * frames interleaved one by one, the table's rounds), and from the
 * diagonal's rounds the diagonal's speed-up over brute force (the two
 * series interleaved frame by frame) and its fps (a figure the machine's
 * speed moves: compared all the same). Frames whose threads waited for a
 * core are left out; a round with a disturbed series is left out of the
 * median where 3 or more rounds are clean (otherwise `loaded`). */
static void print_ratio_lines(const table *vt, const rounds_rec *rr, const diag_rec *d)
{
    char key[80];
    for (int hi = 0; hi < NH; hi++)
        for (int L = 1; L <= NL; L++) {
            const int n = rr->n[hi][L - 1];
            if (!vt->c[hi][L - 1].done || n <= 0)
                continue;
            const bench_ratio f = ceiling_fraction(rr, hi, L - 1);
            snprintf(key, sizeof key, "frames/%d/%d/ceiling_fraction", horizon_of(hi), L);
            bench_ratio_line(stdout, key, &f);
            if (L != hi + 1 || d->n[hi] <= 0)
                continue;
            const bench_ratio fps = diag_fps(d, hi);
            snprintf(key, sizeof key, "frames/%d/%d/fps", horizon_of(hi), L);
            bench_figure_line(stdout, key, &fps);
            const bench_ratio br = brute_speedup(d, hi);
            snprintf(key, sizeof key, "frames/%d/brute_speedup", horizon_of(hi));
            bench_ratio_line(stdout, key, &br);
        }
}

/* One measured series: the VTRA frames with culling off or on, or the
 * static-mesh ceiling; its context, its mesh and its samples. */
typedef struct series {
    ren_ctx *r;
    ter_mesh *m;
    int mode;  /* MODE_VTRA or MODE_STATIC */
    bool cull;
    bool fx;   /* every effect on and the sea surface drawn (the effects series) */
    cell *out;
    int n;
    double vsum, tsum;
    double ft[FRAME_CAP], cpu[FRAME_CAP], up[FRAME_CAP], dr[FRAME_CAP]; /* ms */
    double pc[FRAME_CAP];          /* the process's CPU time over the frame, ms */
    double wt[FRAME_CAP];          /* our threads' run delay over the frame, a share of it */
    double others;                 /* other processes' share of a core over the frames */
    unsigned char bad[FRAME_CAP];  /* its threads waited for a core during the frame */
} series;

enum { MODE_VTRA, MODE_STATIC };

typedef struct bench_ctx {
    const bench_opts *o;
    ren_ctx *r;       /* the VTRA frames */
    ren_ctx *rs;      /* the static ceiling (a second headless context), or NULL */
    ren_ctx *rc;      /* the culled VTRA frames (a third context), or NULL: then r */
    /* Whose mesh each VTRA context holds now (NULL: none or unknown), so
     * that an unchanged mesh is not uploaded again. */
    const void *owner_r, *owner_rc;
    ui_platform *plat;
    const char *backend_name;
    int w, h;
    ter_grid g;
    ter_mesh m[3];    /* culling off, culling on, static */
    uint32_t *culled;
    size_t culled_cap;
    ren_scene scene;
    double hfov;
    series s[3];
    /* How a disturbed frame or round is told (issue 15, session 6): where
     * this process has no more threads than CPUs (threads, counted after
     * the GL contexts were made: ours and llvmpipe's), a frame whose
     * threads waited for a core more than BENCH_CHUNK_TOL of it; where it
     * has more (llvmpipe's default, one thread per core, beside the main
     * thread) its threads can wait for each other, so frames are not judged
     * and a round is disturbed where other processes used more than
     * FRAMES_OTHERS_LIMIT of a core during it (/proc/stat). */
    bool judge_frames;
    int threads, cpus;
    /* the frame counts used (for the header): the table's, the diagonal's */
    int nf_lo[2], nf_hi[2];
    /* progress */
    int done_units, total_units;
    double t_start;
    bool tty;
} bench_ctx;

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile of n doubles (sorted in place), nearest rank. */
static double quantile(double *v, int n, double q)
{
    if (n <= 0)
        return NAN;
    qsort(v, (size_t)n, sizeof *v, cmp_dbl);
    int i = (int)(q * (n - 1) + 0.5);
    return v[i < n ? i : n - 1];
}

static void progress(bench_ctx *c, const char *what)
{
    const int width = 30;
    int fill = c->total_units ? c->done_units * width / c->total_units : width;
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[width] = '\0';
    fprintf(stderr, "%s[%s] %3d/%d %-32s %5.0f s%s", c->tty ? "\r" : "", bar, c->done_units,
            c->total_units, what, bench_now() - c->t_start, c->tty ? "" : "\n");
    fflush(stderr);
}

/* ------------------------------------------------------------ GL */

static int gl_start(bench_ctx *c)
{
    ren_def d = ren_default_def();
    d.width = c->w;
    d.height = c->h;
    d.text = false;
    ren_error err = {{0}};
    const char *force = getenv("AUVSIM_FRAMES_BACKEND"); /* "sdl": test the fallback */
    if (!force || strcmp(force, "sdl") != 0) {
        d.backend = REN_BACKEND_HEADLESS;
        c->r = ren_create(&d, &err);
        if (c->r) {
            /* The ceiling's own context, so that its frames interleave with
             * the VTRA frames (both meshes stay uploaded). */
            c->rs = ren_create(&d, &err);
            if (!c->rs || ren_make_current(c->r) != 0) {
                fprintf(stderr, "auvsim bench frames: no second context (%s): the ceiling is "
                                "measured after the VTRA frames instead of between them\n",
                        err.msg);
                if (c->rs) {
                    ren_destroy(c->rs);
                    c->rs = NULL;
                    ren_make_current(c->r);
                }
            }
            /* The culled series' own context: sharing r with the unculled
             * series would make each overwrite the other's buffers every
             * frame and force full re-uploads. */
            c->rc = ren_create(&d, &err);
            if (!c->rc || ren_make_current(c->r) != 0) {
                if (c->rc) {
                    ren_destroy(c->rc);
                    c->rc = NULL;
                }
                ren_make_current(c->r);
            }
            c->backend_name = "EGL surfaceless (Mesa), headless FBO";
            return 0;
        }
        fprintf(stderr, "auvsim bench frames: %s; trying a hidden SDL window\n", err.msg);
    }
    /* The fallback: an SDL window on the offscreen driver (or whatever
     * SDL_VIDEODRIVER names, e.g. x11 under Xvfb), through ui/'s platform. */
    setenv("SDL_VIDEODRIVER", "offscreen", 0);
    char why[256] = "";
    c->plat = ui_platform_create(c->w, c->h, true, false, why, sizeof why);
    if (!c->plat || ui_platform_make_current(c->plat) != 0) {
        fprintf(stderr, "auvsim bench frames: no GL context: %s\n", why[0] ? why : "make current");
        if (c->plat)
            ui_platform_destroy(c->plat);
        c->plat = NULL;
        return -1;
    }
    ui_platform_set_vsync(c->plat, false);
    d.backend = REN_BACKEND_CURRENT;
    c->r = ren_create(&d, &err);
    if (!c->r) {
        fprintf(stderr, "auvsim bench frames: %s\n", err.msg);
        ui_platform_destroy(c->plat);
        c->plat = NULL;
        return -1;
    }
    static char name[96];
    snprintf(name, sizeof name, "SDL window, video driver %s", ui_platform_driver(c->plat));
    c->backend_name = name;
    return 0;
}

static void gl_stop(bench_ctx *c)
{
    if (c->rc) {
        ren_make_current(c->rc);
        ren_destroy(c->rc);
        ren_make_current(c->r);
    }
    if (c->rs) {
        ren_make_current(c->rs);
        ren_destroy(c->rs);
        ren_make_current(c->r);
    }
    ren_destroy(c->r);
    if (c->plat)
        ui_platform_destroy(c->plat);
}

/* ------------------------------------------------------------ frames */

static double proc_cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void camera_at(bench_ctx *c, const pose *eye, const pose *look)
{
    pose p = *look;
    p.x = eye->x, p.y = eye->y, p.z = eye->z;
    double H[16];
    pose_hmatrix(&p, H);
    ren_orbit orbit = ren_orbit_default();
    ren_camera_for_view(REN_VIEW_COCKPIT, &orbit, H, NULL, 0.0, 0.0, &c->scene.cam);
}

/* One frame of a series at path index i; its time goes into the series
 * when `record`. A VTRA frame: the mesh follows the eye (and is culled),
 * is uploaded, drawn. A static frame: the mesh built at the path's start,
 * uploaded once, drawn from the start looking the way the path looks. */
static double frame(bench_ctx *c, series *s, int i, bool record)
{
    const pose *p = &flight[i % PATH_FRAMES];
    ren_make_current(s->r);
    /* The run delay of all our threads (the main one and llvmpipe's) is
     * read around the frame, outside its timing. */
    bench_probe probe;
    if (record)
        bench_probe_start(&probe);
    const double c0 = proc_cpu_s();
    double t0 = bench_now(), t1 = t0, t2 = t0, verts = (double)s->m->vert_count;
    if (s->mode == MODE_VTRA) {
        camera_at(c, p, p);
        /* The mesh changed when a level shifted, or when the placement
         * point moved with morph bands to re-blend (ter_vtra_update); an
         * unchanged mesh still in this context's buffers is not uploaded
         * again (the pilot uploads only what the terrain thread replaced). */
        const double opr = s->m->pr, opc = s->m->pc;
        int shifted = 0;
        ter_vtra_update(s->m, p->x, p->y, &shifted);
        const bool moved = s->m->pr != opr || s->m->pc != opc;
        const void **owner = s->r == c->r ? &c->owner_r : (s->r == c->rc ? &c->owner_rc : NULL);
        const bool changed = shifted > 0 || (s->m->p.morph && s->m->p.levels > 1 && moved) ||
                             !owner || *owner != (const void *)s;
        const uint32_t *idx = s->m->index;
        size_t n = s->m->tri_count;
        verts = (double)s->m->vert_count;
        if (s->cull) {
            double hd, pt;
            ren_camera_heading_pitch(&c->scene.cam, &hd, &pt);
            ter_frustum fr = {p->x, p->y, p->z, hd, pt, c->hfov, c->scene.cam.vfov,
                              c->scene.cam.far_m};
            ter_cull_stats st;
            n = ter_cull(s->m, true, hd, c->hfov, &fr, c->culled, c->culled_cap, &st);
            idx = c->culled;
            verts = (double)st.verts_out;
        }
        t1 = bench_now();
        if (changed || s->cull) { /* culling changes the index every frame */
            ren_terrain_upload(s->r, s->m, idx, n);
            if (owner)
                *owner = s;
        }
        t2 = bench_now();
    } else {
        camera_at(c, &flight[0], p);
    }
    c->scene.effects = s->fx ? REN_FX_ALL : 0;
    c->scene.water_surface = s->fx;
    ren_frame_begin(s->r, &c->scene);
    ren_draw_scene(s->r, &c->scene);
    ren_frame_end(s->r);
    ren_finish(s->r);
    double t3 = bench_now();
    const double c3 = proc_cpu_s();
    if (record && s->n < FRAME_CAP) {
        s->pc[s->n] = (c3 - c0) * 1e3;
        s->wt[s->n] = bench_probe_wait(&probe);
        s->bad[s->n] = c->judge_frames && s->wt[s->n] > BENCH_CHUNK_TOL;
        s->ft[s->n] = (t3 - t0) * 1e3;
        s->cpu[s->n] = (t1 - t0) * 1e3;
        s->up[s->n] = (t2 - t1) * 1e3;
        s->dr[s->n] = (t3 - t2) * 1e3;
        s->vsum += verts;
        s->tsum += (double)ren_get_stats(s->r).terrain_tris;
        s->n++;
    }
    return t3 - t0;
}

static int mesh_build(bench_ctx *c, ter_mesh *m, int H, int L)
{
    c->owner_r = c->owner_rc = NULL; /* a rebuilt mesh is uploaded afresh */
    ter_vtra_params p = ter_vtra_default();
    p.horizon = H;
    p.levels = L;
    p.max_res = 1;
    return ter_vtra_build(&c->g, &p, flight[0].x, flight[0].y, m) == TER_OK ? 0 : -1;
}

static void series_start(bench_ctx *c, series *s, ren_ctx *r, ter_mesh *m, int mode, bool cull,
                         cell *out, int H, int L)
{
    (void)c;
    s->r = r;
    s->m = m;
    s->mode = mode;
    s->cull = cull;
    s->fx = false;
    s->out = out;
    s->n = 0;
    s->vsum = s->tsum = 0;
    s->others = 0;
    memset(out, 0, sizeof *out);
    out->horizon = H;
    out->levels = L;
    out->culling = cull;
    out->formula = ter_vtra_formula(H, L, 1);
}

/* The q-quantile of v[0..n-1] over the frames that were not disturbed
 * (all of them when `all`). */
static double quantile_kept(const double *v, const unsigned char *bad, int n, bool all, double q)
{
    double tmp[FRAME_CAP];
    int k = 0;
    for (int i = 0; i < n && i < FRAME_CAP; i++)
        if (all || !bad[i])
            tmp[k++] = v[i];
    return quantile(tmp, k, q);
}

/* A frame index is disturbed when any series' frame there was, so that the
 * interleaved series keep the same path positions. */
static void series_join_bad(series *const *s, int ns)
{
    for (int i = 0; i < s[0]->n; i++) {
        unsigned char b = 0;
        for (int k = 0; k < ns; k++)
            b |= i < s[k]->n ? s[k]->bad[i] : 0;
        for (int k = 0; k < ns; k++)
            if (i < s[k]->n)
                s[k]->bad[i] = b;
    }
}

static void series_finish(series *s)
{
    cell *e = s->out;
    const int n = s->n;
    if (n <= 0)
        return;
    int clean = 0;
    for (int i = 0; i < n; i++)
        clean += !s->bad[i];
    /* Fewer than half the frames undisturbed: the sample measured the
     * machine's load; every frame counts and the cell says so. */
    const bool all = clean < BENCH_CLEAN_SHARE * n;
    e->frames = n;
    e->clean = clean;
    e->others = s->others;
    e->disturbed = all || s->others > FRAMES_OTHERS_LIMIT;
    e->verts = s->vsum / n;
    e->tris = s->tsum / n;
    e->p5_ms = quantile_kept(s->ft, s->bad, n, all, 0.05);
    e->p95_ms = quantile_kept(s->ft, s->bad, n, all, 0.95);
    e->fps = 1e3 / quantile_kept(s->ft, s->bad, n, all, 0.5);
    e->cpu_ms = quantile_kept(s->cpu, s->bad, n, all, 0.5);
    e->upload_ms = quantile_kept(s->up, s->bad, n, all, 0.5);
    e->draw_ms = quantile_kept(s->dr, s->bad, n, all, 0.5);
    e->proc_cpu_ms = quantile_kept(s->pc, s->bad, n, all, 0.5);
    e->wait = quantile_kept(s->wt, s->bad, n, true, 0.5);
    e->done = true;
}

/* A frame's expected cost here (llvmpipe on 2 cores: about 11 ms for the
 * 1280 x 720 fill and 50 M triangles a second), from the cell's formula
 * alone, so that the frame counts below depend on the cell, not on the
 * machine's speed at that minute: two runs draw the same path positions. */
static double frame_cost_guess_ms(int H, int L)
{
    return 11.0 + 2.0 * (double)ter_vtra_formula(H, L, 1) * 2e-5;
}

/* Measured frames per series for a cell whose frames cost about cost_ms:
 * about budget_ms of frames, at least 8, at most cap. */
static int frames_for(double cost_ms, double budget_ms, int cap)
{
    int n = (int)(budget_ms / cost_ms + 0.5);
    return n < 8 ? 8 : (n > cap ? cap : n);
}

/* The threads of this process that have run for more than 20 ms so far
 * (ours and llvmpipe's rasterizers; Mesa's idle helper threads do not
 * count), from /proc/self/task/TID/schedstat's first field; 0 where it
 * cannot be read. */
static int busy_threads(void)
{
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return 0;
    int n = 0;
    for (const struct dirent *e; (e = readdir(d)) != NULL;) {
        if (e->d_name[0] == '.')
            continue;
        char path[300];
        snprintf(path, sizeof path, "/proc/self/task/%s/schedstat", e->d_name);
        FILE *f = fopen(path, "r");
        if (!f)
            continue;
        unsigned long long run = 0;
        if (fscanf(f, "%llu", &run) == 1 && run > 20000000ull)
            n++;
        fclose(f);
    }
    closedir(d);
    return n;
}

static void note_frames(bench_ctx *c, int which, int nf)
{
    if (c->nf_lo[which] == 0 || nf < c->nf_lo[which])
        c->nf_lo[which] = nf;
    if (nf > c->nf_hi[which])
        c->nf_hi[which] = nf;
}

/* Run series s[0..ns-1] frame by frame in turn (the same path index for
 * each): warm_n frames unrecorded, then n_frames recorded, a fixed count
 * (not a time), so the same path positions are measured whatever the
 * machine's speed; then the disturbed frames are joined across series.
 * Only where the frames take over FRAMES_SLOW_CAP times cost_ms (a machine
 * that busy: the figures are loaded) does it stop after 8 frames and
 * that much time, so that a loaded run still ends. */
static void run_interleaved(bench_ctx *c, series *const *s, int ns, int n_frames, double cost_ms)
{
    const bool quick = c->o->quick;
    const int warm_n = quick ? 2 : 3;
    if (n_frames > FRAME_CAP)
        n_frames = FRAME_CAP;
    int i = 0;
    for (; i < warm_n; i++)
        for (int k = 0; k < ns; k++)
            frame(c, s[k], i, false);
    bench_probe run;
    bench_probe_start(&run);
    const double t0 = bench_now(), cap_s = FRAMES_SLOW_CAP * n_frames * ns * cost_ms * 1e-3;
    for (int j = 0; j < n_frames && (j < 8 || bench_now() - t0 < cap_s); j++, i++)
        for (int k = 0; k < ns; k++)
            frame(c, s[k], i, true);
    const double others = bench_probe_others(&run);
    for (int k = 0; k < ns; k++)
        s[k]->others = others;
    series_join_bad(s, ns);
}

/* A cell of the table: VTRA with culling off and on, and the static-mesh
 * ceiling, their frames interleaved when there are two contexts. */
static int measure_cell(bench_ctx *c, cell *off, cell *on, cell *stat, int H, int L)
{
    for (int k = 0; k < 3; k++)
        if (mesh_build(c, &c->m[k], H, L) != 0)
            return -1;
    series *s0 = &c->s[0], *s1 = &c->s[1], *s2 = &c->s[2];
    const double cost = frame_cost_guess_ms(H, L);
    const int nf = c->o->quick ? 8 : frames_for(cost, TABLE_SERIES_MS, TABLE_FRAMES);
    note_frames(c, 0, nf);
    series_start(c, s0, c->r, &c->m[0], MODE_VTRA, false, off, H, L);
    series_start(c, s1, c->rc ? c->rc : c->r, &c->m[1], MODE_VTRA, true, on, H, L);
    series_start(c, s2, c->rs ? c->rs : c->r, &c->m[2], MODE_STATIC, false, stat, H, L);
    if (c->rs) {
        ren_make_current(c->rs);
        ren_terrain_upload(c->rs, &c->m[2], c->m[2].index, c->m[2].tri_count);
        series *const all[3] = {s0, s2, s1};
        run_interleaved(c, all, 3, nf, cost);
    } else {
        series *const vt[2] = {s0, s1};
        run_interleaved(c, vt, 2, nf, cost);
        ren_terrain_upload(c->r, &c->m[2], c->m[2].index, c->m[2].tri_count);
        c->owner_r = NULL;
        series *const st[1] = {s2};
        run_interleaved(c, st, 1, nf, cost);
    }
    series_finish(s0);
    series_finish(s1);
    series_finish(s2);
    ren_make_current(c->r);
    return 0;
}

/* One of the diagonal's rounds for horizon index hi: the diagonal cell
 * (VTRA, culling off, in the first context) and the brute-force grid (the
 * L = 1 mesh built at the path's start, uploaded once into the ceiling's
 * context, drawn from the start looking the way the path looks), frame by
 * frame in turn; the frame count is fixed by the brute-force grid's size.
 * Recorded in d's round d->n[hi]. */
static int measure_diag(bench_ctx *c, diag_rec *d, int hi)
{
    const int H = horizon_of(hi), L = hi + 1;
    if (d->n[hi] >= BENCH_MAX_ROUNDS)
        return 0;
    if (mesh_build(c, &c->m[0], H, L) != 0 || mesh_build(c, &c->m[2], H, 1) != 0)
        return -1;
    series *s0 = &c->s[0], *s2 = &c->s[2];
    /* the pair's cost: the diagonal cell's frame and the brute-force grid's */
    const double cost = 0.5 * (frame_cost_guess_ms(H, L) + frame_cost_guess_ms(H, 1));
    const int nf = c->o->quick ? 3 : frames_for(frame_cost_guess_ms(H, 1), DIAG_SERIES_MS,
                                                DIAG_FRAMES);
    note_frames(c, 1, nf);
    cell vt, bf;
    series_start(c, s0, c->r, &c->m[0], MODE_VTRA, false, &vt, H, L);
    series_start(c, s2, c->rs ? c->rs : c->r, &c->m[2], MODE_STATIC, false, &bf, H, 1);
    if (c->rs) {
        ren_make_current(c->rs);
        ren_terrain_upload(c->rs, &c->m[2], c->m[2].index, c->m[2].tri_count);
        series *const both[2] = {s0, s2};
        run_interleaved(c, both, 2, nf, cost);
    } else { /* one context: the two series one after the other */
        series *const a[1] = {s0};
        run_interleaved(c, a, 1, nf, frame_cost_guess_ms(H, L));
        ren_terrain_upload(c->r, &c->m[2], c->m[2].index, c->m[2].tri_count);
        c->owner_r = NULL;
        series *const b[1] = {s2};
        run_interleaved(c, b, 1, nf, frame_cost_guess_ms(H, 1));
    }
    series_finish(s0);
    series_finish(s2);
    ren_make_current(c->r);
    if (!vt.done || !bf.done)
        return -1;
    const int k = d->n[hi]++;
    d->fps[hi][k] = vt.fps;
    d->bf[hi][k] = bf.fps;
    d->speedup[hi][k] = vt.fps / bf.fps;
    d->pcpu[hi][k] = vt.proc_cpu_ms;
    d->bad[hi][k] = vt.disturbed || bf.disturbed;
    d->wait[hi][k] = fmax(vt.wait, bf.wait);
    d->others[hi][k] = fmax(vt.others, bf.others);
    d->frames[hi] = vt.frames;
    d->clean_frames[hi] += vt.clean;
    d->all_frames[hi] += vt.frames;
    d->bf_cell[hi] = bf;
    d->vt_cell[hi] = vt;
    return 0;
}

/* The effects series (issue 14): the diagonal cell's VTRA frames, culling
 * off, with every effect on (ren_fx: sun, slope, contours, detail, snow,
 * absorption, caustics, the surface and the vehicle's levels of detail)
 * and the sea surface drawn, interleaved frame by frame with the same
 * cell's plain frames (in their own contexts when there are two), so that
 * the cost of the effects is immune to the rest of the machine's load. */
static void measure_fx(bench_ctx *c, cell *out, cell *plain, int H, int L)
{
    if (mesh_build(c, &c->m[0], H, L) != 0 || mesh_build(c, &c->m[1], H, L) != 0)
        return;
    series *s0 = &c->s[0], *s1 = &c->s[1];
    c->owner_r = c->owner_rc = NULL;
    series_start(c, s0, c->r, &c->m[0], MODE_VTRA, false, plain, H, L);
    series_start(c, s1, c->rc ? c->rc : c->r, &c->m[1], MODE_VTRA, false, out, H, L);
    s1->fx = true;
    series *const both[2] = {s0, s1};
    run_interleaved(c, both, 2, frames_for(frame_cost_guess_ms(H, L), FX_SERIES_MS, FX_FRAMES),
                    frame_cost_guess_ms(H, L));
    series_finish(s0);
    series_finish(s1);
    c->owner_r = c->owner_rc = NULL;
    c->scene.effects = 0;
    c->scene.water_surface = false;
    ren_make_current(c->r);
}

/* Auto-resolution at horizon H: from one level, the controller adds levels
 * while the smoothed frame time is over 60 fps's band. Settled when the
 * count has not changed for settle_s; the fps of the frames since. */
static void measure_auto(bench_ctx *c, cell *out, int H)
{
    ter_auto_params ap = ter_auto_default();
    ap.h_min = ap.h_max = H;
    ap.l_min = 1;
    ap.l_max = NL;
    ap.target_ms = 1000.0 / TARGET_FPS;
    const bool quick = c->o->quick;
    if (quick)
        ap.min_dwell_s = 0.05;
    const double settle_s = quick ? 0.3 : 3.0 * ap.min_dwell_s, cap_s = quick ? 3.0 : 25.0;
    ter_auto_state st = {H, 1, 0, 0};
    series *s = &c->s[0];
    series_start(c, s, c->r, &c->m[0], MODE_VTRA, false, out, H, st.levels);
    ren_make_current(c->r);
    if (mesh_build(c, s->m, H, st.levels) != 0)
        return;
    int changes = 0;
    double start = bench_now(), last = start, changed = start, settle_at = 0;
    for (int i = 0;; i++) {
        double ft = frame(c, s, i, true);
        double now = bench_now();
        const pose *p = &flight[i % PATH_FRAMES];
        float nrm[3];
        double floor_z = ter_depth_normal(&c->g, p->x, p->y, nrm);
        double slope = fabs(nrm[2]) > 1e-6 ? hypot(nrm[0], nrm[1]) / fabs(nrm[2]) : 10;
        int was = st.levels;
        st = ter_auto_step(&ap, st, floor_z - p->z, slope, ft * 1e3, now - last);
        last = now;
        if (st.levels != was) {
            /* new parameters: a full build, as the terrain thread does */
            mesh_build(c, s->m, H, st.levels);
            changes++;
            changed = bench_now();
            settle_at = changed - start;
            s->n = 0; /* keep only the frames after the last change */
            s->vsum = s->tsum = 0;
        }
        if ((now - changed >= settle_s && s->n >= 5) || now - start > cap_s)
            break;
    }
    out->levels = st.levels;
    out->formula = ter_vtra_formula(H, st.levels, 1);
    series_finish(s);
    out->changes = changes;
    out->settle_s = settle_at;
}

/* ------------------------------------------------------------ output */

static bool row_any(const table *t, int hi)
{
    for (int L = 0; L < NL; L++)
        if (t->c[hi][L].done)
            return true;
    return false;
}

static void print_grid(const char *title, const table *tab, bool with_thesis)
{
    printf("\n%s\n%-8s", title, "horizon");
    for (int L = 1; L <= NL; L++)
        printf(with_thesis ? " %15d" : " %8d", L);
    printf("\n");
    for (int hi = 0; hi < NH; hi++) {
        if (!row_any(tab, hi))
            continue;
        printf("%-8d", horizon_of(hi));
        for (int L = 1; L <= NL; L++) {
            const cell *e = &tab->c[hi][L - 1];
            if (!e->done) {
                printf(with_thesis ? " %15s" : " %8s", cell_allowed(hi, L) ? "." : "");
                continue;
            }
            if (with_thesis) {
                char b[32];
                snprintf(b, sizeof b, "%.1f (%.1f)", e->fps, thesis_fps[hi][L - 1]);
                printf(" %15s", b);
            } else {
                printf(" %8.1f", e->fps);
            }
        }
        printf("\n");
    }
}

static void print_fraction_grid(const table *vt, const rounds_rec *rr)
{
    printf("\nVTRA fps as a fraction of the static-mesh ceiling (same cell, same triangles): "
           "median over the rounds of each round's ratio, +- half its range\n%-8s",
           "horizon");
    for (int L = 1; L <= NL; L++)
        printf(" %11d", L);
    printf("\n");
    for (int hi = 0; hi < NH; hi++) {
        if (!row_any(vt, hi))
            continue;
        printf("%-8d", horizon_of(hi));
        for (int L = 1; L <= NL; L++) {
            if (vt->c[hi][L - 1].done && rr->n[hi][L - 1] > 0) {
                const bench_spread f = ceiling_fraction(rr, hi, L - 1).s;
                printf(" %4.0f%%+-%3.0f", 100 * f.median, 100 * (f.max - f.min) / 2);
            } else {
                printf(" %11s", "");
            }
        }
        printf("\n");
    }
}

static void print_cells(const char *title, const table *tab, const table *ceil_tab,
                        const rounds_rec *rr)
{
    printf("\n%s\n%7s %6s %10s %10s %10s %9s %8s %8s %8s %7s %8s %8s %8s %9s %7s\n", title,
           "horizon", "levels", "vertices", "formula", "triangles", "fps", "p5_ms", "p95_ms",
           "1990fps", "ratio", "mesh_ms", "upld_ms", "draw_ms", "ceil_fps", "ceil%");
    for (int hi = 0; hi < NH; hi++)
        for (int L = 1; L <= NL; L++) {
            const cell *e = &tab->c[hi][L - 1];
            if (!e->done)
                continue;
            double th = thesis_fps[hi][L - 1];
            printf("%7d %6d %10.0f %10ld %10.0f %9.1f %8.2f %8.2f %8.1f %7.1f %8.3f %8.3f %8.3f",
                   e->horizon, e->levels, e->verts, e->formula, e->tris, e->fps, e->p5_ms,
                   e->p95_ms, th, th > 0 ? e->fps / th : NAN, e->cpu_ms, e->upload_ms,
                   e->draw_ms);
            const cell *s = ceil_tab ? &ceil_tab->c[hi][L - 1] : NULL;
            if (s && s->done && rr->n[hi][L - 1] > 0)
                printf(" %9.1f %6.0f%%", s->fps, 100 * ceiling_fraction(rr, hi, L - 1).s.median);
            printf("\n");
        }
}

static void csv_row(FILE *f, const cell *e, const char *kind, int hi, double ceil_fps,
                    const bench_spread *frac)
{
    double th = e->levels >= 1 ? thesis_fps[hi][e->levels - 1] : 0;
    fprintf(f, "%d,%d,1,%d,%.0f,%.0f,%.2f,%.3f,%.3f,", e->horizon, e->levels, e->culling,
            e->verts, e->tris, e->fps, e->p5_ms, e->p95_ms);
    if (th > 0)
        fprintf(f, "%.1f,%.2f,", th, e->fps / th);
    else
        fprintf(f, ",,");
    fprintf(f, "%s,%ld,%d,%.4f,%.4f,%.4f,", kind, e->formula, e->frames, e->cpu_ms,
            e->upload_ms, e->draw_ms);
    if (ceil_fps > 0 && frac)
        fprintf(f, "%.2f,%.3f", ceil_fps, frac->median);
    else
        fprintf(f, ",");
    fprintf(f, ",%d,%.2f,", e->changes, e->settle_s);
    if (ceil_fps > 0 && frac)
        fprintf(f, "%.3f,%.3f,%d\n", frac->min, frac->max, frac->n);
    else
        fprintf(f, ",,\n");
}

static int write_csv(const char *path, const table *vt, const table *cu, const table *st,
                     const cell au[NH], const cell fx[NH], const cell fxp[NH],
                     const rounds_rec *rr, const diag_rec *dg)
{
    fio_file out;
    if (fio_open(&out, path) != 0) {
        perror(path);
        return -1;
    }
    FILE *f = out.f;
    fprintf(f, "horizon,levels,max_res,culling,vertices,triangles,fps,p5_ms,p95_ms,thesis_fps,"
               "ratio,table,formula_vertices,frames,mesh_ms,upload_ms,draw_ms,ceiling_fps,"
               "ceiling_fraction,auto_changes,auto_settle_s,ceiling_fraction_min,"
               "ceiling_fraction_max,rounds\n");
    for (int hi = 0; hi < NH; hi++)
        for (int L = 0; L < NL; L++) {
            if (vt->c[hi][L].done) {
                const bench_spread fr = ceiling_fraction(rr, hi, L).s;
                csv_row(f, &vt->c[hi][L], "vtra", hi,
                        st->c[hi][L].done && rr->n[hi][L] > 0 ? st->c[hi][L].fps : 0, &fr);
            }
            if (cu->c[hi][L].done)
                csv_row(f, &cu->c[hi][L], "vtra", hi, 0, NULL);
            if (st->c[hi][L].done)
                csv_row(f, &st->c[hi][L], L == 0 ? "static_full_grid" : "static", hi, 0, NULL);
        }
    for (int hi = 0; hi < NH; hi++)
        if (au[hi].done)
            csv_row(f, &au[hi], "auto", hi, 0, NULL);
    for (int hi = 0; hi < NH; hi++)
        if (fx[hi].done)
            csv_row(f, &fx[hi], "vtra_effects", hi, 0, NULL);
    for (int hi = 0; hi < NH; hi++)
        if (fxp[hi].done)
            csv_row(f, &fxp[hi], "vtra_plain_beside_effects", hi, 0, NULL);
    /* The diagonal's rounds: fps the median over the rounds, the other
     * columns the last round's; frames the frames of one round. */
    for (int hi = 0; hi < NH; hi++)
        if (dg->n[hi] > 0) {
            cell d = dg->vt_cell[hi], b = dg->bf_cell[hi];
            d.fps = diag_fps(dg, hi).s.median;
            b.fps = bench_spread_of(dg->bf[hi], dg->n[hi]).median;
            csv_row(f, &d, "diagonal", hi, 0, NULL);
            csv_row(f, &b, "diagonal_brute_force", hi, 0, NULL);
        }
    if (fio_commit(&out) != 0) {
        perror(path);
        return -1;
    }
    return 0;
}

static cairo_status_t png_to_file(void *f, const unsigned char *data, unsigned int n)
{
    return fwrite(data, 1, n, f) == n ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* The plot: fps against horizon (log 2 axis), fps on a log 10 axis, one
 * colour per level count; measured (culling off) solid with dots, the 1990
 * figures dashed; the 60 fps target dotted. */
static int write_plot(const char *path, const table *vt, const char *subtitle)
{
    const int W = 1100, Hh = 720;
    const double ml = 80, mr = 170, mt = 60, mb = 60;
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, Hh);
    cairo_t *cr = cairo_create(sf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    /* y range: decades covering the data and the thesis */
    double lo = 1e9, hi_v = 0;
    for (int hi = 0; hi < NH; hi++)
        for (int L = 0; L < NL; L++) {
            double v[2] = {vt->c[hi][L].done ? vt->c[hi][L].fps : 0, thesis_fps[hi][L]};
            for (int k = 0; k < 2; k++)
                if (v[k] > 0) {
                    lo = fmin(lo, v[k]);
                    hi_v = fmax(hi_v, v[k]);
                }
        }
    hi_v = fmax(hi_v, TARGET_FPS);
    double y0 = floor(log10(lo)), y1 = ceil(log10(hi_v * 1.25));
    if (y1 <= y0)
        y1 = y0 + 1;
    const double pw = W - ml - mr, ph = Hh - mt - mb;
#define PX(h) (ml + pw * (log2(h) - 4.0) / 6.0)
#define PY(f) (mt + ph * (1.0 - (log10(f) - y0) / (y1 - y0)))
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 13);
    /* grid and ticks */
    cairo_set_line_width(cr, 1);
    for (int d = (int)y0; d <= (int)y1; d++)
        for (int m = 1; m <= 9; m++) {
            double f = m * pow(10, d);
            if (log10(f) > y1 + 1e-9)
                break;
            cairo_set_source_rgb(cr, m == 1 ? 0.75 : 0.9, m == 1 ? 0.75 : 0.9, m == 1 ? 0.75 : 0.9);
            cairo_move_to(cr, ml, PY(f));
            cairo_line_to(cr, ml + pw, PY(f));
            cairo_stroke(cr);
            if (m == 1) {
                char b[32];
                snprintf(b, sizeof b, "%g", f);
                cairo_text_extents_t te;
                cairo_text_extents(cr, b, &te);
                cairo_set_source_rgb(cr, 0, 0, 0);
                cairo_move_to(cr, ml - 8 - te.width, PY(f) + te.height / 2);
                cairo_show_text(cr, b);
            }
        }
    for (int hi = 0; hi < NH; hi++) {
        int h = horizon_of(hi);
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
        cairo_move_to(cr, PX(h), mt);
        cairo_line_to(cr, PX(h), mt + ph);
        cairo_stroke(cr);
        char b[16];
        snprintf(b, sizeof b, "%d", h);
        cairo_text_extents_t te;
        cairo_text_extents(cr, b, &te);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, PX(h) - te.width / 2, mt + ph + 20);
        cairo_show_text(cr, b);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_rectangle(cr, ml, mt, pw, ph);
    cairo_stroke(cr);
    /* the 60 fps target */
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    const double dots[] = {2, 4};
    cairo_set_dash(cr, dots, 2, 0);
    cairo_move_to(cr, ml, PY(TARGET_FPS));
    cairo_line_to(cr, ml + pw, PY(TARGET_FPS));
    cairo_stroke(cr);
    cairo_move_to(cr, ml + 6, PY(TARGET_FPS) - 5);
    cairo_show_text(cr, "60 fps");
    static const double col[NL][3] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17},
                                      {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29},
                                      {0.89, 0.47, 0.76}, {0.30, 0.30, 0.30}};
    const double dash[] = {8, 5};
    for (int L = 1; L <= NL; L++) {
        const double *c = col[L - 1];
        /* 1990, dashed */
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        cairo_set_line_width(cr, 1.5);
        cairo_set_dash(cr, dash, 2, 0);
        bool started = false;
        for (int hi = 0; hi < NH; hi++) {
            double f = thesis_fps[hi][L - 1];
            if (f <= 0)
                continue;
            if (!started)
                cairo_move_to(cr, PX(horizon_of(hi)), PY(f));
            else
                cairo_line_to(cr, PX(horizon_of(hi)), PY(f));
            started = true;
        }
        cairo_stroke(cr);
        /* measured, solid with dots */
        cairo_set_dash(cr, NULL, 0, 0);
        cairo_set_line_width(cr, 2.5);
        started = false;
        for (int hi = 0; hi < NH; hi++) {
            const cell *e = &vt->c[hi][L - 1];
            if (!e->done)
                continue;
            if (!started)
                cairo_move_to(cr, PX(e->horizon), PY(e->fps));
            else
                cairo_line_to(cr, PX(e->horizon), PY(e->fps));
            started = true;
        }
        cairo_stroke(cr);
        for (int hi = 0; hi < NH; hi++) {
            const cell *e = &vt->c[hi][L - 1];
            if (!e->done)
                continue;
            cairo_arc(cr, PX(e->horizon), PY(e->fps), 3.5, 0, 2 * TER_PI);
            cairo_fill(cr);
        }
        /* legend */
        double ly = mt + 10 + 24 * (L - 1), lx = ml + pw + 18;
        cairo_set_line_width(cr, 2.5);
        cairo_move_to(cr, lx, ly);
        cairo_line_to(cr, lx + 22, ly);
        cairo_stroke(cr);
        cairo_set_line_width(cr, 1.5);
        cairo_set_dash(cr, dash, 2, 0);
        cairo_move_to(cr, lx + 28, ly);
        cairo_line_to(cr, lx + 50, ly);
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0);
        char b[32];
        snprintf(b, sizeof b, "%d level%s", L, L > 1 ? "s" : "");
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, lx + 58, ly + 4);
        cairo_show_text(cr, b);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ml + pw + 18, mt + 10 + 24 * NL + 10);
    cairo_show_text(cr, "solid: measured");
    cairo_move_to(cr, ml + pw + 18, mt + 10 + 24 * NL + 28);
    cairo_show_text(cr, "dashed: 1990 SGI");
    cairo_move_to(cr, ml + pw + 18, mt + 10 + 24 * NL + 46);
    cairo_show_text(cr, "(thesis Fig 4.6)");
    cairo_set_font_size(cr, 16);
    cairo_move_to(cr, ml, 26);
    cairo_show_text(cr, "auvsim bench frames: VTRA frames per second, culling off, max resolution 1");
    cairo_set_font_size(cr, 12);
    cairo_move_to(cr, ml, 46);
    cairo_show_text(cr, subtitle);
    cairo_set_font_size(cr, 14);
    cairo_move_to(cr, ml + pw / 2 - 90, Hh - 14);
    cairo_show_text(cr, "horizon (posts, log scale)");
    cairo_save(cr);
    cairo_move_to(cr, 24, mt + ph / 2 + 70);
    cairo_rotate(cr, -TER_PI / 2);
    cairo_show_text(cr, "frames per second (log scale)");
    cairo_restore(cr);
#undef PX
#undef PY
    fio_file out;
    cairo_status_t stc = CAIRO_STATUS_WRITE_ERROR;
    if (fio_open(&out, path) == 0)
        stc = cairo_surface_write_to_png_stream(sf, png_to_file, out.f);
    cairo_destroy(cr);
    cairo_surface_destroy(sf);
    if (stc != CAIRO_STATUS_SUCCESS || fio_commit(&out) != 0) {
        fio_abort(&out);
        fprintf(stderr, "auvsim bench frames: %s: %s\n", path,
                stc != CAIRO_STATUS_SUCCESS ? cairo_status_to_string(stc) : strerror(errno));
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ the bench */

/* The cells a run covers: every allowed cell, or a few for --quick. */
static bool cell_in_run(const bench_ctx *c, int hi, int L)
{
    if (!cell_allowed(hi, L))
        return false;
    /* AUVSIM_FRAMES_CELLS="512/5,1024/7": only these cells (and no
     * auto-resolution), to look at a few cells again */
    const char *only = getenv("AUVSIM_FRAMES_CELLS");
    if (only && *only) {
        char want[32];
        snprintf(want, sizeof want, "%d/%d", horizon_of(hi), L);
        for (const char *q = only; (q = strstr(q, want)) != NULL; q++)
            if ((q == only || q[-1] == ',') && (q[strlen(want)] == ',' || q[strlen(want)] == '\0'))
                return true;
        return false;
    }
    if (!c->o->quick)
        return true;
    return (hi == 0 && L == 1) || (hi == 2 && L == 3) || (hi == 4 && L == 5);
}

static bool auto_in_run(const bench_ctx *c, int hi)
{
    const char *only = getenv("AUVSIM_FRAMES_CELLS");
    if (only && *only)
        return false;
    return !c->o->quick || hi == 2;
}

static table vt_t, cu_t, st_t;
static cell au[NH], fx_diag[NH], fx_plain[NH];
static rounds_rec rounds_t;
static diag_rec diag_t;

int bench_frames(const bench_opts *o)
{
    static bench_ctx c;
    memset(&c, 0, sizeof c);
    table *vt = &vt_t, *cu = &cu_t, *st = &st_t;
    memset(vt, 0, sizeof *vt);
    memset(cu, 0, sizeof *cu);
    memset(st, 0, sizeof *st);
    memset(au, 0, sizeof au);
    memset(fx_diag, 0, sizeof fx_diag);
    memset(fx_plain, 0, sizeof fx_plain);
    c.o = o;
    c.w = o->width > 0 ? o->width : 1280;
    c.h = o->height > 0 ? o->height : 720;
    c.tty = isatty(2);
    /* platform.md: Mesa's per-frame allocations fault pages in at ~10 us
     * each with stock malloc; the same settings as GLIBC_TUNABLES
     * mmap_threshold=32 MiB, trim_threshold=1 GiB, made from here so a
     * plain run gets steady frames. The shader disk cache only slows the
     * first run. */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
    path_make();

    ter_error terr;
    if (ter_world(&c.g, "bay", &terr) != TER_OK) {
        fprintf(stderr, "auvsim bench frames: %s\n", terr.msg);
        return 1;
    }
    /* buffers for the biggest cell of the run, allocated once */
    size_t vmax = 0, tmax = 0, bmax = 0;
    for (int hi = 0; hi < NH; hi++)
        for (int L = 1; L <= NL; L++) {
            /* the brute-force grid (L = 1) of every diagonal cell too */
            if (!cell_in_run(&c, hi, L) && !(auto_in_run(&c, hi) && cell_allowed(hi, L)) &&
                !(L == 1 && cell_in_run(&c, hi, hi + 1)))
                continue;
            ter_vtra_params p = ter_vtra_default();
            p.horizon = horizon_of(hi);
            p.levels = L;
            p.max_res = 1;
            size_t nv, nt, nb;
            if (ter_vtra_capacity(&p, &nv, &nt, &nb) == TER_OK) {
                vmax = nv > vmax ? nv : vmax;
                tmax = nt > tmax ? nt : tmax;
                bmax = nb > bmax ? nb : bmax;
            }
        }
    bool nomem = false;
    for (int k = 0; k < 3; k++) {
        ter_mesh *m = &c.m[k];
        m->verts = malloc(vmax * sizeof *m->verts);
        m->index = malloc(3 * tmax * sizeof *m->index);
        m->blocks = malloc(bmax * sizeof *m->blocks);
        m->vert_cap = vmax;
        m->tri_cap = tmax;
        m->block_cap = bmax;
        nomem = nomem || !m->verts || !m->index || !m->blocks;
    }
    c.culled = malloc(3 * tmax * sizeof *c.culled);
    c.culled_cap = tmax;
    int rc = 0;
    if (nomem || !c.culled) {
        fprintf(stderr, "auvsim bench frames: out of memory for 3 meshes of %zu vertices\n", vmax);
        rc = 1;
        goto out;
    }
    if (gl_start(&c) != 0) {
        rc = 3;
        goto out;
    }

    c.scene = ren_scene_default();
    c.scene.vehicle = false;
    c.scene.pool = false;
    c.scene.water_surface = false;
    c.scene.trail = false;
    c.scene.terrain = true;
    c.scene.terrain_colour = true;
    c.scene.terrain_grid = false;
    c.scene.ramp_min = 0;
    c.scene.ramp_max = 3200;
    c.scene.effects = 0; /* the plain scene: the thesis's table; effects in their own series */
    camera_at(&c, &flight[0], &flight[0]);
    c.hfov = 2 * atan(tan(c.scene.cam.vfov / 2) * (double)c.w / (double)c.h);

    /* Which threads do the work: a few untimed frames of the first cell,
     * then count the threads that ran (see judge_frames). */
    if (mesh_build(&c, &c.m[0], 16, 1) == 0) {
        series *w = &c.s[0];
        cell scratch;
        series_start(&c, w, c.r, &c.m[0], MODE_VTRA, false, &scratch, 16, 1);
        for (int i = 0; i < 12; i++)
            frame(&c, w, i, false);
    }
    c.threads = busy_threads();
    c.cpus = (int)sysconf(_SC_NPROCESSORS_ONLN);
    c.judge_frames = c.threads > 0 && c.threads <= c.cpus;

    double alt_min = 1e9;
    for (int i = 0; i < PATH_FRAMES; i++)
        alt_min = fmin(alt_min, ter_depth(&c.g, flight[i].x, flight[i].y) - flight[i].z);

    const int rounds = o->quick ? 1 : 3;
    const int diag_rounds = o->quick ? 2 : DIAG_ROUNDS;
    rounds_rec *rr = &rounds_t;
    memset(rr, 0, sizeof *rr);
    diag_rec *dg = &diag_t;
    memset(dg, 0, sizeof *dg);
    for (int hi = 0; hi < NH; hi++) {
        for (int L = 1; L <= NL; L++)
            c.total_units += cell_in_run(&c, hi, L) ? rounds : 0;
        c.total_units += cell_in_run(&c, hi, hi + 1) ? diag_rounds : 0;
        c.total_units += auto_in_run(&c, hi) ? 1 : 0;
        c.total_units += cell_in_run(&c, hi, hi + 1) ? 1 : 0; /* the effects series */
    }
    c.t_start = bench_now();
    char what[64];
    /* Rounds: the whole table three times, minutes apart; each cell's fps
     * are those of the round where its VTRA frames ran fastest (the least
     * disturbed by the rest of the machine), with that round's culling-on
     * and ceiling series, which ran interleaved with it; the fractions of
     * the ceiling are medians of every round's ratio (rounds_rec). After
     * each round of the table, an equal share of the diagonal's rounds
     * (diag_rec: the fps figures and the speed-ups over brute force), so
     * that those are spread over the whole run. */
    int diag_done = 0;
    for (int round = 0; round < rounds; round++) {
        for (int hi = 0; hi < NH; hi++)
            for (int L = 1; L <= NL; L++) {
                if (!cell_in_run(&c, hi, L))
                    continue;
                snprintf(what, sizeof what, "round %d/%d H %d L %d", round + 1, rounds,
                         horizon_of(hi), L);
                progress(&c, what);
                cell off, on, stat;
                const int ok = measure_cell(&c, &off, &on, &stat, horizon_of(hi), L) == 0;
                if (ok && off.done && stat.done && rr->n[hi][L - 1] < BENCH_MAX_ROUNDS) {
                    const int k = rr->n[hi][L - 1]++;
                    rr->vt[hi][L - 1][k] = off.fps;
                    rr->st[hi][L - 1][k] = stat.fps;
                    rr->bad[hi][L - 1][k] = off.disturbed || stat.disturbed;
                }
                if (!ok)
                    fprintf(stderr, "\nauvsim bench frames: cannot build H %d L %d\n",
                            horizon_of(hi), L);
                else if (!vt->c[hi][L - 1].done || off.fps > vt->c[hi][L - 1].fps) {
                    vt->c[hi][L - 1] = off;
                    cu->c[hi][L - 1] = on;
                    st->c[hi][L - 1] = stat;
                }
                c.done_units++;
            }
        for (const int until = diag_rounds * (round + 1) / rounds; diag_done < until; diag_done++)
            for (int hi = 0; hi < NH; hi++) {
                if (!cell_in_run(&c, hi, hi + 1))
                    continue;
                snprintf(what, sizeof what, "diagonal %d/%d H %d L %d", diag_done + 1,
                         diag_rounds, horizon_of(hi), hi + 1);
                progress(&c, what);
                if (measure_diag(&c, dg, hi) != 0)
                    fprintf(stderr, "\nauvsim bench frames: cannot build the diagonal H %d\n",
                            horizon_of(hi));
                c.done_units++;
            }
    }
    for (int hi = 0; hi < NH; hi++) {
        if (!auto_in_run(&c, hi))
            continue;
        snprintf(what, sizeof what, "auto-resolution H %d", horizon_of(hi));
        progress(&c, what);
        measure_auto(&c, &au[hi], horizon_of(hi));
        c.done_units++;
    }
    for (int hi = 0; hi < NH; hi++) {
        if (!cell_in_run(&c, hi, hi + 1))
            continue;
        snprintf(what, sizeof what, "effects on, H %d L %d", horizon_of(hi), hi + 1);
        progress(&c, what);
        measure_fx(&c, &fx_diag[hi], &fx_plain[hi], horizon_of(hi), hi + 1);
        c.done_units++;
    }
    progress(&c, "done");
    fprintf(stderr, "%s", c.tty ? "\n" : "");
    const double run_s = bench_now() - c.t_start;

    /* ---- stdout */
    bench_print_header(o, "auvsim bench frames: the thesis's Fig 4.6 frame-rate table");
    printf("# GL: %s; backend: %s; %dx%d; frame time: CLOCK_MONOTONIC from the mesh update to "
           "glFinish\n",
           ren_info(c.r), c.backend_name, c.w, c.h);
    const char *lp = getenv("LP_NUM_THREADS");
    printf("# world: bay %dx%d posts at %.0f m; path: 3 km circle through the origin, 40 m deep "
           "(%.0f m above the floor at least), 7.5 m/frame, nose 10+-3 deg down, cockpit view; "
           "morph on\n",
           c.g.cols, c.g.rows, c.g.dx, alt_min);
    printf("# malloc: mmap_threshold 32 MiB, trim_threshold 1 GiB (mallopt); "
           "MESA_SHADER_CACHE_DISABLE=%s; LP_NUM_THREADS=%s; run %.0f s%s\n",
           getenv("MESA_SHADER_CACHE_DISABLE"), lp ? lp : "(default: one per core)", run_s,
           o->quick ? " (--quick: a few cells, few frames)" : "");
    int fr_all = 0, fr_clean = 0;
    for (int hi = 0; hi < NH; hi++) {
        fr_all += dg->all_frames[hi];
        fr_clean += dg->clean_frames[hi];
    }
    printf("# method: the table %d rounds (each cell's three series frame by frame in turn, a "
           "fixed %d..%d frames a series by the cell's size; fps the best round, fractions of "
           "the ceiling the median of the rounds); the diagonal %d rounds spread over the run "
           "(%d after each round of the table: the diagonal cell and the brute-force grid frame "
           "by frame in turn on the same path positions, %d..%d frames a series; fps and "
           "speed-up the median of the rounds)\n",
           rounds, c.nf_lo[0], c.nf_hi[0], diag_rounds, diag_rounds / rounds, c.nf_lo[1],
           c.nf_hi[1]);
    if (c.judge_frames)
        printf("# disturbed: %d working threads (ours and llvmpipe's) on %d cores, so a frame "
               "whose threads waited for a core more than %.0f%% of it (schedstat run delay) is "
               "left out, and a series with fewer than half its frames clean, or a round in which "
               "other processes used more than %.2f of a core, is disturbed; a figure uses the "
               "rounds with no disturbed series where %d or more are, all rounds otherwise "
               "(loaded); the diagonal kept %d of %d frames\n",
               c.threads, c.cpus, 100 * BENCH_CHUNK_TOL, FRAMES_OTHERS_LIMIT, BENCH_MIN_CLEAN,
               fr_clean, fr_all);
    else
        printf("# disturbed: %d working threads (ours and llvmpipe's) on %d cores: they wait for "
               "each other, so no frame is judged by its run delay (wait%% says how much they "
               "waited); a round in which other processes used more than %.2f of a core "
               "(/proc/stat) is disturbed; a figure uses the rounds with no disturbed series "
               "where %d or more are, all rounds otherwise (loaded)\n",
               c.threads, c.cpus, FRAMES_OTHERS_LIMIT, BENCH_MIN_CLEAN);

    print_grid("Frames per second, culling off, max resolution 1; in brackets the 1990 SGI "
               "IRIS 4D/240VGX (thesis Fig 4.6)",
               vt, true);
    print_grid("Frames per second, culling on (heading sector + block frustum)", cu, false);
    print_grid("Ceiling: frames per second of the same mesh uploaded once, no VTRA work "
               "(levels 1 = brute-force full 2H x 2H grid)",
               st, false);
    print_fraction_grid(vt, rr);
    print_cells("Cells, culling off (ms columns are medians; mesh = ter_vtra_update, upld = "
                "ren_terrain_upload, draw = begin..glFinish)",
                vt, st, rr);
    print_cells("Cells, culling on", cu, NULL, rr);
    print_cells("Cells, static ceiling", st, NULL, rr);

    printf("\nThe diagonal, %d rounds spread over the run: the diagonal cell (VTRA, culling off) "
           "and the brute-force grid (the whole 2H x 2H square at full resolution, uploaded "
           "once) frame by frame in turn on the same path positions\n",
           diag_rounds);
    printf("(medians over the rounds, spread half their range; clean: rounds used / run, ! "
           "loaded; cpu_ms: the process's CPU time per diagonal frame, llvmpipe's threads too; "
           "wait%%: the median frame's run delay, in per cent of the frame; others: other "
           "processes' share of a core in the median round; table_fps: the table's best round)\n");
    printf("%7s %6s %7s %10s %10s %9s %7s %8s %9s %7s %7s %8s %7s %7s %10s\n", "horizon",
           "levels",
           "frames", "bf_verts", "bf_tris", "bf_fps", "fps", "spread", "speedup", "spread",
           "clean", "cpu_ms", "wait%", "others", "table_fps");
    for (int hi = 0; hi < NH; hi++) {
        if (dg->n[hi] <= 0)
            continue;
        const bench_ratio f = diag_fps(dg, hi), sp = brute_speedup(dg, hi);
        const bench_spread bf = bench_spread_of(dg->bf[hi], dg->n[hi]);
        const bench_spread pc = bench_spread_of(dg->pcpu[hi], dg->n[hi]);
        const bench_spread wt = bench_spread_of(dg->wait[hi], dg->n[hi]);
        const bench_spread ot = bench_spread_of(dg->others[hi], dg->n[hi]);
        const cell *b = &dg->bf_cell[hi];
        char cl[16];
        snprintf(cl, sizeof cl, "%d/%d%s", f.clean, f.rounds, f.all_used ? "!" : "");
        printf("%7d %6d %7d %10.0f %10.0f %9.2f %7.1f %7.1f%% %8.2fx %6.1f%% %7s %8.2f %7.1f "
               "%7.2f",
               horizon_of(hi), hi + 1, dg->frames[hi], b->verts, b->tris, bf.median,
               f.s.median, f.s.pct, sp.s.median, sp.s.pct, cl, pc.median, 100 * wt.median,
               ot.median);
        if (vt->c[hi][hi].done)
            printf(" %10.1f", vt->c[hi][hi].fps);
        printf("\n");
    }
    print_ratio_lines(vt, rr, dg);

    bool any_auto = false;
    for (int hi = 0; hi < NH; hi++)
        any_auto = any_auto || au[hi].done;
    if (any_auto) {
        printf("\nAuto-resolution (ter_auto_step, target %.0f fps, horizon held, from 1 level, "
               "culling off)\n",
               TARGET_FPS);
        printf("%7s %8s %10s %10s %9s %8s %8s %9s %10s\n", "horizon", "settled", "vertices",
               "triangles", "fps", "p5_ms", "p95_ms", "changes", "settle_s");
        for (int hi = 0; hi < NH; hi++) {
            const cell *a = &au[hi];
            if (!a->done)
                continue;
            printf("%7d %8d %10.0f %10.0f %9.1f %8.2f %8.2f %9d %10.1f\n", a->horizon, a->levels,
                   a->verts, a->tris, a->fps, a->p5_ms, a->p95_ms, a->changes, a->settle_s);
        }
    }

    bool any_fx = false;
    for (int hi = 0; hi < NH; hi++)
        any_fx = any_fx || fx_diag[hi].done;
    if (any_fx) {
        char names[160];
        ren_fx_format(REN_FX_ALL, names, sizeof names);
        printf("\nThe diagonal with every effect on (%s; sea surface drawn), culling off, "
               "interleaved frame by frame with the plain scene after the table\n", names);
        printf("%7s %7s %10s %9s %8s %8s %12s %8s\n", "horizon", "levels", "triangles", "fps",
               "p5_ms", "p95_ms", "plain_fps", "cost");
        for (int hi = 0; hi < NH; hi++) {
            const cell *e = &fx_diag[hi], *p = &fx_plain[hi];
            if (!e->done)
                continue;
            printf("%7d %7d %10.0f %9.1f %8.2f %8.2f %12.1f", e->horizon, e->levels, e->tris,
                   e->fps, e->p5_ms, e->p95_ms, p->done ? p->fps : NAN);
            if (p->done && e->fps > 0)
                printf(" %+7.1fms", 1000.0 / e->fps - 1000.0 / p->fps);
            printf("\n");
        }
    }

    /* ---- targets */
    printf("\nTargets (reported, not asserted):\n");
    int diag_n = 0, diag_ok = 0;
    double diag_min = 1e9;
    printf("  diagonal H = 16 x 2^(L-1) at %.0f fps or more:", TARGET_FPS);
    for (int hi = 0; hi < NH; hi++) {
        /* the diagonal's rounds' median fps; the table's best round without them */
        const cell *d = &vt->c[hi][hi];
        if (!d->done && dg->n[hi] <= 0)
            continue;
        const double fps = dg->n[hi] > 0 ? diag_fps(dg, hi).s.median : d->fps;
        diag_n++;
        diag_ok += fps >= TARGET_FPS;
        diag_min = fmin(diag_min, fps);
        printf(" %d/%d %.0f", horizon_of(hi), hi + 1, fps);
    }
    if (diag_n)
        printf("\n    %d of %d diagonal cells meet it (slowest %.1f fps): %s\n", diag_ok, diag_n,
               diag_min, diag_ok == diag_n ? "MET" : "NOT MET");
    else
        printf(" (no diagonal cell in this run)\n");
    int fr_n = 0, fr_ok = 0;
    double fr_min = 1e9, fr_v[NH * NL];
    for (int hi = 0; hi < NH; hi++)
        for (int L = 0; L < NL; L++)
            if (vt->c[hi][L].done && st->c[hi][L].done && rr->n[hi][L] > 0) {
                double f = ceiling_fraction(rr, hi, L).s.median;
                fr_v[fr_n++] = f;
                fr_ok += f >= CEILING_FRACTION;
                fr_min = fmin(fr_min, f);
            }
    if (fr_n) {
        double dsum = 0;
        int dn = 0;
        for (int hi = 0; hi < NH; hi++)
            if (vt->c[hi][hi].done && st->c[hi][hi].done && rr->n[hi][hi] > 0) {
                dsum += ceiling_fraction(rr, hi, hi).s.median;
                dn++;
            }
        double med = quantile(fr_v, fr_n, 0.5);
        printf("  VTRA at %.0f%% of the static-mesh ceiling or more: %d of %d cells (median "
               "%.0f%%, lowest %.0f%%, diagonal mean %.0f%%): %s\n",
               100 * CEILING_FRACTION, fr_ok, fr_n, 100 * med, 100 * fr_min,
               dn ? 100 * dsum / dn : NAN, fr_ok == fr_n ? "MET" : "NOT MET");
    }

    /* ---- files */
    if (o->csv_path) {
        if (write_csv(o->csv_path, vt, cu, st, au, fx_diag, fx_plain, rr, dg) != 0)
            rc = 1;
        else
            printf("\nCSV: %s\n", o->csv_path);
    }
    char plot[1024];
    if (o->plot_path) {
        snprintf(plot, sizeof plot, "%s", o->plot_path);
    } else if (o->csv_path) {
        snprintf(plot, sizeof plot, "%s", o->csv_path);
        char *dot = strrchr(plot, '.'), *slash = strrchr(plot, '/');
        if (dot && (!slash || dot > slash))
            *dot = '\0';
        strncat(plot, ".png", sizeof plot - strlen(plot) - 1);
    } else {
        snprintf(plot, sizeof plot, "frames.png");
    }
    char sub[256];
    const char *info = ren_info(c.r), *paren = strchr(info, ')');
    int info_len = paren ? (int)(paren - info) + 1 : (int)strlen(info);
    snprintf(sub, sizeof sub, "%dx%d, %.*s, %s; bay, cockpit view; frame = mesh update .. glFinish",
             c.w, c.h, info_len > 60 ? 60 : info_len, info,
             c.plat ? "SDL window" : "EGL surfaceless");
    if (write_plot(plot, vt, sub) != 0)
        rc = 1;
    else
        printf("plot: %s\n", plot);

    gl_stop(&c);
out:
    for (int k = 0; k < 3; k++) {
        free(c.m[k].verts);
        free(c.m[k].index);
        free(c.m[k].blocks);
    }
    free(c.culled);
    ter_grid_free(&c.g);
    return rc;
}
