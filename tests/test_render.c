/* SPDX-License-Identifier: MIT
 * render/: frames drawn headless (EGL surfaceless on llvmpipe) and checked
 * by their pixels; the PNG writer; the null backend. */
#include "harness.h"
#include "ren.h"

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
    ENSURE_NEAR(c.eye.z, -20, 1e-9);
    ENSURE_NEAR(c.fwd[2], 1, 1e-12);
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

const test_case test_render_cases[] = {
    {"frame_pixels", test_frame_pixels},
    {"nonfinite_vertices", test_nonfinite_vertices},
    {"screenshot_png", test_screenshot_png},
    {"views", test_views},
    {"null_backend", test_null_backend},
    {NULL, NULL},
};
