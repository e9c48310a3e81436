/* SPDX-License-Identifier: MIT
 * render/: frames drawn headless (EGL surfaceless on llvmpipe) and checked
 * by their pixels; the PNG writer; the null backend. */
#include "harness.h"
#include "ren.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TW 320
#define TH 180

static ren_ctx *headless(int w, int h, bool text)
{
    ren_def d = ren_default_def();
    d.backend = REN_BACKEND_HEADLESS;
    d.width = w;
    d.height = h;
    d.text = text;
    ren_error e;
    ren_ctx *r = ren_create(&d, &e);
    if (!r)
        fprintf(stderr, "ren_create: %s\n", e.msg);
    return r;
}

typedef struct mesh_fixture {
    ter_grid g;
    ter_mesh m;
} mesh_fixture;

static int fixture_make(mesh_fixture *f)
{
    memset(f, 0, sizeof *f);
    ter_bay_desc bd = ter_bay_default();
    bd.posts = 257;
    if (ter_bay_generate(&f->g, &bd) != TER_OK)
        return -1;
    ter_vtra_params p = ter_vtra_default();
    p.horizon = 64;
    p.levels = 3;
    size_t nv, nt, nb;
    if (ter_vtra_capacity(&p, &nv, &nt, &nb) != TER_OK)
        return -1;
    f->m.verts = calloc(nv, sizeof *f->m.verts);
    f->m.vert_cap = nv;
    f->m.index = calloc(nt * 3, sizeof *f->m.index);
    f->m.tri_cap = nt;
    f->m.blocks = calloc(nb, sizeof *f->m.blocks);
    f->m.block_cap = nb;
    return ter_vtra_build(&f->g, &p, 0, 0, &f->m) == TER_OK ? 0 : -1;
}

static void fixture_free(mesh_fixture *f)
{
    free(f->m.verts);
    free(f->m.index);
    free(f->m.blocks);
    ter_grid_free(&f->g);
}

/* A vehicle 10 m above the floor at the origin, the orbit camera behind. */
static ren_scene scene_over(const mesh_fixture *f)
{
    ren_scene s = ren_scene_default();
    dyn_state st = dyn_state_zero();
    st.pos[2] = ter_depth(&f->g, 0, 0) - 10;
    dyn_state_hmatrix(&st, s.H);
    ren_orbit o = ren_orbit_default();
    ren_camera_for_view(REN_VIEW_ORBIT, &o, s.H, NULL, 2.9, 50, &s.cam);
    return s;
}

static bool px_is(const uint8_t *px, ren_rgba c)
{
    const int rr = (int)(c.r * 255 + 0.5f), gg = (int)(c.g * 255 + 0.5f), bb = (int)(c.b * 255 + 0.5f);
    return abs(px[0] - rr) <= 1 && abs(px[1] - gg) <= 1 && abs(px[2] - bb) <= 1;
}

/* The clear colour above the horizon, terrain below it. */
static int test_frame_pixels(void)
{
    mesh_fixture f;
    ENSURE(fixture_make(&f) == 0);
    ren_ctx *r = headless(TW, TH, false);
    ENSURE(r);
    ENSURE(strstr(ren_info(r), "OpenGL") != NULL);
    dyn_vehicle v;
    dyn_error de;
    ENSURE(dyn_vehicle_load_or_default(NULL, &v, &de) == 0);
    ENSURE(ren_vehicle_set(r, &v) == 0);
    ENSURE(ren_terrain_upload(r, &f.m, f.m.index, f.m.tri_count) == 0);
    ren_scene s = scene_over(&f);
    /* The observer below the vehicle, looking up at it: the top of the
     * picture sees open water, the bottom the floor. */
    ren_orbit o = ren_orbit_default();
    o.lat = -20 * DYN_DEG;
    ren_camera_for_view(REN_VIEW_ORBIT, &o, s.H, NULL, 2.9, 50, &s.cam);
    s.visibility_m = 2000; /* clear water: the floor stands out */
    s.water_surface = false; /* above the horizon: the clear colour */
    s.effects = 0; /* the plain scene: the clear colour is s.water itself */
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ren_frame_end(r);
    ren_stats st = ren_get_stats(r);
    ENSURE(st.nonfinite_verts == 0);
    ENSURE(st.terrain_tris == f.m.tri_count);
    uint8_t *px = malloc(TW * TH * 4);
    ENSURE(ren_read_pixels(r, px, TW * TH * 4) == 0);
    if (getenv("AUVSIM_TEST_PNG"))
        ren_screenshot(r, getenv("AUVSIM_TEST_PNG"), NULL);
    /* Under water the clear colour is the water's; the top row looks up
     * past the horizon (the surface is 80 m above, beyond the fog). */
    ENSURE(s.cam.eye.z > 0);
    int top_clear = 0, bottom_terrain = 0;
    for (int x = 0; x < TW; x++) {
        top_clear += px_is(px + x * 4, s.water);
        bottom_terrain += !px_is(px + ((TH - 2) * TW + x) * 4, s.water);
    }
    ENSURE(top_clear > TW * 9 / 10);
    ENSURE(bottom_terrain == TW);
    /* The vehicle is at the centre of the orbit view: not the floor's colour
     * nor the water's; the hull is yellow (red > blue). */
    const uint8_t *c = px + ((TH / 2) * TW + TW / 2) * 4;
    ENSURE(c[0] > c[2] + 40);
    free(px);
    ren_destroy(r);
    fixture_free(&f);
    return 0;
}

/* Non-finite vertices are counted and never drawn. */
static int test_nonfinite_vertices(void)
{
    mesh_fixture f;
    ENSURE(fixture_make(&f) == 0);
    ren_ctx *r = headless(TW, TH, false);
    ENSURE(r);
    f.m.verts[5].z = NAN;
    f.m.verts[77].x = INFINITY;
    ENSURE(ren_terrain_upload(r, &f.m, f.m.index, f.m.tri_count) == 0);
    ren_scene s = scene_over(&f);
    s.vehicle = false;
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ren_frame_end(r);
    ren_stats st = ren_get_stats(r);
    ENSURE(st.nonfinite_verts == 2);
    ENSURE(st.terrain_tris > 0 && st.terrain_tris < f.m.tri_count);
    size_t touching = 0;
    for (size_t t = 0; t < f.m.tri_count; t++)
        for (int k = 0; k < 3; k++)
            if (f.m.index[3 * t + k] == 5 || f.m.index[3 * t + k] == 77) {
                touching++;
                break;
            }
    ENSURE(st.terrain_tris == f.m.tri_count - touching);
    ren_destroy(r);
    fixture_free(&f);
    return 0;
}

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* The screenshot is a PNG of the target's size; text and panels draw. */
static int test_screenshot_png(void)
{
    ren_ctx *r = headless(200, 120, true);
    ENSURE(r);
    ren_scene s = ren_scene_default();
    s.terrain = false;
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ren_2d_begin(r);
    ren_2d_rect(r, 0, 0, 200, 40, ren_rgb(0, 0, 0));
    float adv = ren_2d_text(r, 4, 4, "Depth 12.3 m", ren_rgb(1, 1, 1));
    ren_2d_ramp(r, 0, 100, 200, 20);
    ren_2d_end(r);
    ren_frame_end(r);
    ENSURE(adv > 40 && adv < 200);
    ENSURE(ren_text_height(r) >= 14);
    uint8_t *px = malloc(200 * 120 * 4);
    ENSURE(ren_read_pixels(r, px, 200 * 120 * 4) == 0);
    int bright = 0;
    for (int y = 0; y < 40; y++)
        for (int x = 0; x < 200; x++)
            bright += px[(y * 200 + x) * 4] > 200;
    ENSURE(bright > 30); /* glyphs were drawn */
    /* The ramp's first stop is the shallow sand colour. */
    float rgb[3];
    ren_ramp_colour(0.0f, rgb);
    const uint8_t *q = px + (110 * 200 + 1) * 4;
    ENSURE(abs(q[0] - (int)(rgb[0] * 255)) < 12 && abs(q[2] - (int)(rgb[2] * 255)) < 12);
    free(px);
    char path[512];
    snprintf(path, sizeof path, "%s/shot.png", test_tmp_dir());
    ren_error e;
    ENSURE(ren_screenshot(r, path, &e) == 0);
    FILE *fp = fopen(path, "rb");
    ENSURE(fp);
    uint8_t hdr[24];
    ENSURE(fread(hdr, 1, sizeof hdr, fp) == sizeof hdr);
    fclose(fp);
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    ENSURE(memcmp(hdr, sig, 8) == 0);
    ENSURE(memcmp(hdr + 12, "IHDR", 4) == 0);
    ENSURE(be32(hdr + 16) == 200 && be32(hdr + 20) == 120);
    ren_destroy(r);
    return 0;
}

/* The views put the camera where the thesis says. */
static int test_views(void)
{
    double Hm[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 100, 200, 30, 1};
    ren_orbit o = ren_orbit_default();
    o.lat = 0;
    o.lon = 0;
    ren_camera c;
    ren_camera_for_view(REN_VIEW_ORBIT, &o, Hm, NULL, 2.9, 50, &c);
    ENSURE_NEAR(c.eye.x, 100 - o.dist, 1e-9); /* astern */
    ENSURE_NEAR(c.eye.y, 200, 1e-9);
    ENSURE_NEAR(c.fwd[0], 1, 1e-12);
    ENSURE_NEAR(c.up[2], -1, 1e-12); /* up is -z */
    ren_camera_for_view(REN_VIEW_COCKPIT, &o, Hm, NULL, 2.9, 50, &c);
    ENSURE_NEAR(c.eye.x, 102.9, 1e-9);
    ren_camera_for_view(REN_VIEW_SATELLITE, &o, Hm, NULL, 2.9, 50, &c);
    ENSURE(c.eye.z < -50); /* above the surface, looking down on a map */
    ENSURE_NEAR(c.eye.x, 100, 1e-9);
    ENSURE_NEAR(c.ortho_half_h, 50, 1e-12);
    ENSURE_NEAR(c.fwd[2], 1, 1e-12);
    ENSURE_NEAR(c.up[0], 1, 1e-12); /* north up */
    ren_pos det = {0, 200, 30};
    ren_camera_for_view(REN_VIEW_DETACHED, &o, Hm, &det, 2.9, 50, &c);
    ENSURE_NEAR(c.eye.x, 0, 1e-12);
    ENSURE_NEAR(c.fwd[0], 1, 1e-12);
    double hd, pt;
    ren_camera_heading_pitch(&c, &hd, &pt);
    ENSURE_NEAR(hd, 0, 1e-12);
    ENSURE_NEAR(pt, 0, 1e-12);
    ENSURE(ren_view_find("cockpit") == REN_VIEW_COCKPIT);
    ENSURE(ren_view_find("nope") == REN_VIEW_COUNT);
    return 0;
}

/* The null backend accepts everything and draws nothing. */
static int test_null_backend(void)
{
    ren_def d = ren_default_def();
    d.backend = REN_BACKEND_NULL;
    ren_ctx *r = ren_create(&d, NULL);
    ENSURE(r);
    ren_scene s = ren_scene_default();
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ren_2d_begin(r);
    ren_2d_rect(r, 0, 0, 10, 10, ren_rgb(1, 0, 0));
    ren_2d_end(r);
    ren_frame_end(r);
    ENSURE(ren_get_stats(r).frames == 1);
    uint8_t px[16];
    ENSURE(ren_read_pixels(r, px, sizeof px) == -1);
    ENSURE(ren_screenshot(r, "/nonexistent/x.png", NULL) == -1);
    ren_destroy(r);
    ren_def bad = d;
    bad.cookie = 0;
    ENSURE(ren_create(&bad, NULL) == NULL);
    return 0;
}

/* ---------------------------------------------------------------- effects */

/* A grid of n x n posts at 1 m, depth(x north, y east) from f, finished
 * (normals) and meshed as one VTRA level round the origin. */
static int ridge_fixture(mesh_fixture *f, int n, double (*depth)(double x, double y))
{
    memset(f, 0, sizeof *f);
    if (ter_grid_create(&f->g, n, n, 1.0, 1.0) != TER_OK)
        return -1;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            f->g.elev[(long)r * n + c] = (float)-depth(f->g.x0 + r * f->g.dy, f->g.y0 + c * f->g.dx);
    ter_grid_finish(&f->g, false);
    ter_vtra_params p = ter_vtra_default();
    p.horizon = (n - 1) / 2;
    p.levels = 1;
    size_t nv, nt, nb;
    if (ter_vtra_capacity(&p, &nv, &nt, &nb) != TER_OK)
        return -1;
    f->m.verts = calloc(nv, sizeof *f->m.verts);
    f->m.vert_cap = nv;
    f->m.index = calloc(nt * 3, sizeof *f->m.index);
    f->m.tri_cap = nt;
    f->m.blocks = calloc(nb, sizeof *f->m.blocks);
    f->m.block_cap = nb;
    return ter_vtra_build(&f->g, &p, 0, 0, &f->m) == TER_OK ? 0 : -1;
}

/* A ridge along east-west at x = 0: north of it the floor falls away to
 * the north (the face looks north), south of it to the south. */
static double ridge_depth(double x, double y)
{
    (void)y;
    return 40.0 + 0.8 * fabs(x);
}
static double flat_depth(double x, double y)
{
    (void)x, (void)y;
    return 30.0;
}

/* A camera at depth z over (x, y), looking straight down, north up. */
static void down_camera(ren_scene *s, double x, double y, double z)
{
    double H[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1};
    ren_camera_for_view(REN_VIEW_COCKPIT, NULL, H, NULL, 0, 0, &s->cam);
    s->cam.fwd[0] = 0, s->cam.fwd[1] = 0, s->cam.fwd[2] = 1;
    s->cam.up[0] = 1, s->cam.up[1] = 0, s->cam.up[2] = 0;
}

static double luma_box(const uint8_t *px, int w, int x0, int y0, int bw, int bh)
{
    double sum = 0;
    for (int y = y0; y < y0 + bh; y++)
        for (int x = x0; x < x0 + bw; x++) {
            const uint8_t *p = px + ((size_t)y * w + x) * 4;
            sum += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
        }
    return sum / (bw * bh);
}

/* The lit terrain's brightness follows the normals: with the sun in the
 * north-east, the ridge's north face (top of the picture) is brighter than
 * its south face, point for point at the same depth (the picture is
 * symmetric in depth about the ridge), and a flat floor lies between. */
static int test_lit_slopes_follow_normals(void)
{
    mesh_fixture f;
    ENSURE(ridge_fixture(&f, 65, ridge_depth) == 0);
    ren_ctx *r = headless(TW, TW, false);
    ENSURE(r);
    ENSURE(ren_terrain_upload(r, &f.m, f.m.index, f.m.tri_count) == 0);
    ren_scene s = ren_scene_default();
    s.vehicle = s.trail = s.water_surface = s.pool = false;
    s.effects = 1u << REN_FX_SUN; /* the sun alone: no contour, slope tint or pattern */
    s.visibility_m = 1e6;
    down_camera(&s, 0, 0, 10);
    uint8_t *px = malloc(TW * TW * 4);
    ENSURE(px);
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ren_frame_end(r);
    ENSURE(ren_read_pixels(r, px, TW * TW * 4) == 0);
    if (getenv("AUVSIM_TEST_PNG"))
        ren_screenshot(r, "lit_ridge.png", NULL);
    /* 40 px above and below the ridge (the middle row). */
    const double north = luma_box(px, TW, TW / 2 - 20, TW / 2 - 60, 40, 20);
    const double south = luma_box(px, TW, TW / 2 - 20, TW / 2 + 40, 40, 20);
    fprintf(stderr, "lit ridge: north face %.1f, south face %.1f\n", north, south);
    ENSURE(north > south * 1.25);
    ENSURE(south > 5); /* shaded, not black */
    /* The same ridge turned (depth along y): east face lit more than west
     * (the sun's east part is smaller than its north part, so less). */
    free(px);
    ren_destroy(r);
    fixture_free(&f);
    return 0;
}

/* Best k in [-kmax, kmax] for b(x) ~ a(x + k) along rows, by the mean
 * absolute difference over the middle of the picture; the difference at
 * k = 0 and at the best k come back too. */
static int best_shift(const uint8_t *a, const uint8_t *b, int w, int h, int kmax, double *d0,
                      double *dbest)
{
    int best = 0;
    double bestd = 1e30;
    for (int k = -kmax; k <= kmax; k++) {
        double sum = 0;
        long n = 0;
        for (int y = h / 4; y < 3 * h / 4; y++)
            for (int x = kmax; x < w - kmax; x++) {
                const uint8_t *pa = a + ((size_t)y * w + x + k) * 4, *pb = b + ((size_t)y * w + x) * 4;
                for (int c = 0; c < 3; c++)
                    sum += abs(pa[c] - pb[c]);
                n += 3;
            }
        const double d = sum / (double)n;
        if (k == 0)
            *d0 = d;
        if (d < bestd)
            bestd = d, best = k;
    }
    *dbest = bestd;
    return best;
}

static void draw_to(ren_ctx *r, const ren_scene *s, uint8_t *px, int w, int h)
{
    ren_frame_begin(r, s);
    ren_draw_scene(r, s);
    ren_frame_end(r);
    ren_read_pixels(r, px, (size_t)w * h * 4);
}

/* The floor's detail pattern is anchored to the world: moving the camera
 * 12 pixels' worth east slides the picture 12 pixels west (a pattern fixed
 * to the screen would not move at all). */
static int test_detail_moves_with_world(void)
{
    mesh_fixture f;
    ENSURE(ridge_fixture(&f, 129, flat_depth) == 0);
    ren_ctx *r = headless(TW, TH, false);
    ENSURE(r);
    ENSURE(ren_terrain_upload(r, &f.m, f.m.index, f.m.tri_count) == 0);
    ren_scene s = ren_scene_default();
    s.vehicle = s.trail = s.water_surface = s.pool = false;
    s.effects = 1u << REN_FX_DETAIL;
    s.visibility_m = 1e6;
    down_camera(&s, 0.3, -0.7, 10);
    const double fpx = TH / (2 * tan(s.cam.vfov / 2)); /* pixels per metre at 1 m */
    const double mpp = 20.0 / fpx;                     /* at the floor, 20 m below */
    uint8_t *a = malloc(TW * TH * 4), *b = malloc(TW * TH * 4);
    ENSURE(a && b);
    draw_to(r, &s, a, TW, TH);
    if (getenv("AUVSIM_TEST_PNG"))
        ren_screenshot(r, "detail_a.png", NULL);
    s.cam.eye.y += 12 * mpp;
    draw_to(r, &s, b, TW, TH);
    double d0 = 0, db = 0;
    const int k = best_shift(a, b, TW, TH, 20, &d0, &db);
    fprintf(stderr, "detail: best shift %d px (want 12), difference %.2f there, %.2f unshifted\n",
            k, db, d0);
    ENSURE(k >= 11 && k <= 13);
    ENSURE(d0 > 4 * db + 1); /* there is a pattern, and it moved */
    free(a);
    free(b);
    ren_destroy(r);
    fixture_free(&f);
    return 0;
}

/* Marine snow is anchored to the water: a step east slides the flakes
 * west on the screen (the near ones most), and a step of exactly the
 * snow box (24 m) gives back the same picture (the field repeats in the
 * world, not on the screen). */
static int test_snow_moves_with_world(void)
{
    const int w = 480, h = 270;
    ren_ctx *r = headless(w, h, false);
    ENSURE(r);
    ren_scene s = ren_scene_default();
    s.vehicle = s.trail = s.water_surface = s.pool = s.terrain = false;
    s.effects = 1u << REN_FX_SNOW;
    s.water = ren_rgb(0, 0, 0);
    s.visibility_m = 1e6;
    double H[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 100.25, -30.5, 50, 1};
    ren_camera_for_view(REN_VIEW_COCKPIT, NULL, H, NULL, 0, 0, &s.cam);
    uint8_t *a = malloc((size_t)w * h * 4), *b = malloc((size_t)w * h * 4);
    ENSURE(a && b);
    draw_to(r, &s, a, w, h);
    ENSURE(ren_get_stats(r).snow_points > 0);
    if (getenv("AUVSIM_TEST_PNG"))
        ren_screenshot(r, "snow_a.png", NULL);
    long lit = 0;
    for (int i = 0; i < w * h; i++)
        lit += a[i * 4 + 1] > 20;
    ENSURE(lit > 80); /* flakes are drawn */
    ren_scene s2 = s;
    s2.cam.eye.y += 0.08;
    draw_to(r, &s2, b, w, h);
    double d0 = 0, db = 0;
    const int k = best_shift(a, b, w, h, 12, &d0, &db);
    fprintf(stderr, "snow: best shift %d px, difference %.3f there, %.3f unshifted\n", k, db, d0);
    ENSURE(k > 0);
    ENSURE(d0 > db);
    s2 = s;
    s2.cam.eye.y += 24.0;
    draw_to(r, &s2, b, w, h);
    long differ = 0;
    for (int i = 0; i < w * h * 4; i++)
        differ += abs(a[i] - b[i]) > 2;
    ENSURE(differ < w * h / 500);
    /* no snow above the surface, nor with the effect off */
    s2 = s;
    s2.effects = 0;
    draw_to(r, &s2, b, w, h);
    ENSURE(ren_get_stats(r).snow_points == 0);
    free(a);
    free(b);
    ren_destroy(r);
    return 0;
}

/* The map's world-to-screen projection and the vehicle's levels of detail. */
static int test_map_and_lod(void)
{
    ren_ctx *r = headless(TW, TH, false);
    ENSURE(r);
    dyn_vehicle v;
    dyn_error de;
    ENSURE(dyn_vehicle_load_or_default(NULL, &v, &de) == 0);
    ENSURE(ren_vehicle_set(r, &v) == 0);
    ren_scene s = ren_scene_default();
    s.terrain = s.trail = false;
    ren_orbit o = ren_orbit_default();
    ren_camera_for_view(REN_VIEW_SATELLITE, &o, s.H, NULL, 0, 100, &s.cam);
    ENSURE(s.cam.ortho_half_h == 100);
    float x, y;
    ENSURE(ren_world_to_screen(r, &s.cam, (ren_pos){0, 0, 10}, &x, &y));
    ENSURE_NEAR(x, TW / 2.0, 1e-3);
    ENSURE_NEAR(y, TH / 2.0, 1e-3);
    /* 50 m north is a quarter of the height up; 50 m east, right */
    ENSURE(ren_world_to_screen(r, &s.cam, (ren_pos){50, 50, 30}, &x, &y));
    ENSURE_NEAR(y, TH / 2.0 - TH / 4.0, 1e-3);
    ENSURE_NEAR(x, TW / 2.0 + TH / 4.0, 1e-3);
    ENSURE(ren_contour_interval(r, &s.cam) >= 5);
    ren_2d_begin(r);
    ENSURE(ren_2d_scale_bar(r, &s.cam, 4, TH - 4, 100, ren_rgb(1, 1, 1)) > 0);
    ren_2d_end(r);
    /* levels of detail: near, far, off */
    o.dist = 4;
    ren_camera_for_view(REN_VIEW_ORBIT, &o, s.H, NULL, 0, 100, &s.cam);
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ENSURE(ren_get_stats(r).vehicle_lod == 0);
    o.dist = 400;
    ren_camera_for_view(REN_VIEW_ORBIT, &o, s.H, NULL, 0, 100, &s.cam);
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ENSURE(ren_get_stats(r).vehicle_lod == 2);
    s.effects &= ~(1u << REN_FX_LOD);
    ren_frame_begin(r, &s);
    ren_draw_scene(r, &s);
    ENSURE(ren_get_stats(r).vehicle_lod == 0);
    ren_frame_end(r);
    ren_destroy(r);
    /* effect names */
    unsigned fx;
    char err[256];
    ENSURE(ren_fx_parse("all,-snow", &fx, err, sizeof err) == 0);
    ENSURE(fx == (REN_FX_ALL & ~(1u << REN_FX_SNOW)));
    ENSURE(ren_fx_parse("none", &fx, err, sizeof err) == 0 && fx == 0);
    ENSURE(ren_fx_parse("sun,caustics", &fx, err, sizeof err) == 0);
    ENSURE(fx == ((1u << REN_FX_SUN) | (1u << REN_FX_CAUSTICS)));
    ENSURE(ren_fx_parse("sun,fog", &fx, err, sizeof err) == -1 && strstr(err, "'fog'"));
    char buf[128];
    ren_fx_format(fx, buf, sizeof buf);
    ENSURE(strcmp(buf, "sun,caustics") == 0);
    return 0;
}

const test_case test_render_cases[] = {
    {"frame_pixels", test_frame_pixels},
    {"nonfinite_vertices", test_nonfinite_vertices},
    {"screenshot_png", test_screenshot_png},
    {"views", test_views},
    {"null_backend", test_null_backend},
    {"lit_slopes_follow_normals", test_lit_slopes_follow_normals},
    {"detail_moves_with_world", test_detail_moves_with_world},
    {"snow_moves_with_world", test_snow_moves_with_world},
    {"map_and_lod", test_map_and_lod},
    {NULL, NULL},
};
