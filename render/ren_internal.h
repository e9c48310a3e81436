/* SPDX-License-Identifier: MIT
 * render/ internals shared by ren_gl.c (context, programs, 2-D, pixels),
 * ren_text.c (the glyph atlas) and ren_scene.c (terrain, vehicle, pool,
 * water, trail, cameras). Not part of the contract. */
#ifndef AUVSIM_REN_INTERNAL_H
#define AUVSIM_REN_INTERNAL_H

#include "ren.h"

#include <epoxy/gl.h>

/* A vertex of the lit object program (vehicle, pool, trail, water). */
typedef struct ren_overt {
    float x, y, z;
    float nx, ny, nz;
    float r, g, b, a;
} ren_overt;

/* A vertex of the 2-D batch. */
typedef struct ren_v2 {
    float x, y, u, v;
    uint8_t rgba[4];
} ren_v2;

typedef struct ren_glyph {
    float u0, v0, u1, v1; /* atlas coordinates */
    int w, h;             /* quad size, pixels */
    int advance;
} ren_glyph;

/* A static mesh of the object program. */
typedef struct ren_omesh {
    GLuint vao, vbo;
    GLsizei count; /* vertices (triangles * 3, or line vertices) */
} ren_omesh;

typedef struct ren_prog {
    GLuint id;
    GLint u_vp, u_model, u_offset, u_cam_z, u_vis, u_fog, u_mode, u_rmin, u_rmax, u_ramp,
        u_light, u_lit, u_tint, u_screen, u_tex;
    /* effects (issue 14) */
    GLint u_fx, u_map, u_cam_mod, u_contour, u_time, u_kview, u_ksun, u_amb, u_sky, u_box,
        u_snow_off, u_px;
} ren_prog;

/* The GLSL every 3-D program shares: the uniforms of ren_set_common, the
 * fog (per channel when absorption is on), the sunlight reaching a depth,
 * the caustics, and a lattice hash periodic over REN_PERIOD_M.
 *
 * World-anchored patterns: a fragment's world position would lose its
 * centimetres in float 300 km out, so the CPU passes the camera's position
 * modulo REN_PERIOD_M (in double) and the shaders add it to the camera-
 * relative position; every pattern is periodic over REN_PERIOD_M (integer
 * frequencies, lattices that divide it), so the wrap is invisible. */
#define REN_PERIOD_M 4096.0
#define REN_GLSL_COMMON                                                                    \
    "uniform float u_cam_z; uniform float u_vis; uniform vec3 u_fog;\n"                   \
    "uniform vec3 u_kview; uniform vec3 u_ksun; uniform float u_amb;\n"                    \
    "uniform int u_fx; uniform int u_map; uniform vec3 u_cam_mod; uniform float u_time;\n" \
    "vec3 fogged(vec3 c, vec3 rel) {\n"                                                    \
    "  if (u_map != 0) return c;\n"                                                        \
    "  float d = length(rel);\n"                                                           \
    "  float depth = rel.z + u_cam_z;\n"                                                   \
    "  float under;\n"                                                                     \
    "  if (u_cam_z >= 0.0) under = d;\n"                                                   \
    "  else if (depth <= 0.0) under = 0.0;\n"                                              \
    "  else under = d * depth / (depth - u_cam_z);\n"                                      \
    "  vec3 f = exp(-2.0 * under / u_vis * u_kview);\n"                                    \
    "  return mix(u_fog, c, f);\n"                                                         \
    "}\n"                                                                                  \
    "vec3 sunlight(float depth) {\n"                                                       \
    "  return vec3(u_amb) + (1.0 - u_amb) * exp(-u_ksun * max(depth, 0.0));\n"              \
    "}\n"                                                                                  \
    "float caustic(vec2 w, float depth) {\n"                                               \
    "  vec2 p = w * (6.2831853 / 4096.0);\n"                                               \
    "  float t = u_time;\n"                                                                \
    "  float v1 = sin(dot(p, vec2(2731.0, 1187.0)) + 1.1 * t)\n"                           \
    "           + sin(dot(p, vec2(-1543.0, 2618.0)) - 0.9 * t + sin(dot(p, vec2(640.0, 384.0))));\n" \
    "  float v2 = sin(dot(p, vec2(-1920.0, -2265.0)) + 0.7 * t)\n"                         \
    "           + sin(dot(p, vec2(2944.0, -1408.0)) - 1.3 * t + sin(dot(p, vec2(-512.0, 896.0))));\n" \
    "  float c = 1.0 - min(min(abs(v1), abs(v2)), 1.0);\n" /* two crossing line sets: a net */ \
    "  c = c * c; c = c * c;\n"                                                            \
    "  float blur = clamp(length(fwidth(w)) * 2.0, 0.0, 1.0);\n"                           \
    "  return 0.6 * mix(c, 0.12, blur) * exp(-depth / 7.0);\n"                            \
    "}\n"

/* ren_fx bits as the shaders test them. */
#define REN_GLSL_FX                                                                        \
    "const int FX_SUN = 1; const int FX_SLOPE = 2; const int FX_CONTOURS = 4;\n"           \
    "const int FX_DETAIL = 8; const int FX_SNOW = 16; const int FX_ABSORB = 32;\n"          \
    "const int FX_CAUSTICS = 64; const int FX_SURFACE = 128;\n"

/* The sun: direction towards it (world, unit), from above, a little from
 * the north-east; the map's hillshade light from the north-west, 45 deg up
 * (the cartographers' convention). */
#define REN_SUN_X 0.42f
#define REN_SUN_Y 0.28f
#define REN_SUN_Z (-0.86f)

#define REN_2D_CAP 49152 /* vertices per batch flush (16384 triangles) */
#define REN_ATLAS 512

struct ren_ctx {
    ren_def def;
    ren_backend backend;
    int width, height;
    char info[256];
    ren_stats stats;
    /* HEADLESS */
    void *egl_display, *egl_context;
    GLuint fbo, fbo_colour, fbo_depth;
    /* programs */
    ren_prog terrain, object, flat2d;
    /* terrain */
    GLuint ter_vao, ter_vbo, ter_ibo;
    size_t ter_vcap, ter_tcap;
    size_t ter_tris;
    double ter_origin_x, ter_origin_y;
    float *ter_stage;     /* vcap * 6 floats: positions and normals, packed */
    bool have_terrain;
    /* objects: the hull at three levels of detail */
    ren_omesh hull_lod[3], fin, blade, pool_tris, pool_lines, unit_quad;
    double veh_length;     /* nose to tail, m (chooses the level of detail) */
    bool have_vehicle;
    double fin_pos[8][3];  /* hinge positions, body */
    double prop_pos[2][3];
    double fin_span, fin_chord;
    /* trail */
    GLuint trail_vao, trail_vbo;
    ren_pos *trail;       /* ring, def.trail_points */
    int trail_head, trail_count;
    ren_overt *trail_stage;
    /* water (dynamic quad, its own program) */
    GLuint water_vao, water_vbo;
    ren_prog water;
    /* marine snow: fixed seeds in the unit cube, wrapped round the eye */
    ren_prog snow;
    GLuint snow_vao, snow_vbo;
    int snow_count;
    /* 2-D */
    GLuint b2_vao, b2_vbo, atlas;
    ren_v2 *b2;
    int b2_count;
    bool in_2d;
    ren_glyph glyph[96];
    int line_h;
    bool have_font;
    float white_u, white_v;
    /* pixels */
    uint8_t *pixels, *pixels_flip;
    size_t pixels_size;
};

/* ren_text.c */
int ren_text_init(ren_ctx *r, uint8_t *atlas_pixels, ren_error *err);

/* ren_scene.c */
int ren_scene_init(ren_ctx *r, ren_error *err);
void ren_scene_fini(ren_ctx *r);

/* ren_fx.c: effects, the water surface, marine snow */
int ren_fx_init(ren_ctx *r, ren_error *err);
void ren_fx_fini(ren_ctx *r);
void ren_locate(ren_prog *p);
void ren_camera_vp(const ren_ctx *r, const ren_camera *c, float vp[16]);
/* The uniforms of REN_GLSL_COMMON, from the scene (and the light). */
void ren_set_common(const ren_prog *p, const ren_scene *s, const float *vp);
/* The fog / clear colour under water at the camera's depth. */
ren_rgba ren_water_colour(const ren_scene *s);
void ren_draw_water(ren_ctx *r, const ren_scene *s, const float *vp);
void ren_draw_snow(ren_ctx *r, const ren_scene *s, const float *vp);

/* ren_gl.c */
GLuint ren_program_build(const char *vs, const char *fs, ren_error *err);
/* The same from NULL-terminated lists of source parts (C keeps each string
 * literal under 4095 characters). */
GLuint ren_program_build_v(const char *const *vs, const char *const *fs, ren_error *err);
void ren_omesh_make(ren_omesh *m, const ren_overt *v, size_t n);
void ren_omesh_free(ren_omesh *m);

#endif
