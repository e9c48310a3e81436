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
} ren_prog;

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
    /* objects */
    ren_omesh hull, fin, blade, pool_tris, pool_lines, unit_quad;
    bool have_vehicle;
    double fin_pos[8][3];  /* hinge positions, body */
    double prop_pos[2][3];
    double fin_span, fin_chord;
    /* trail */
    GLuint trail_vao, trail_vbo;
    ren_pos *trail;       /* ring, def.trail_points */
    int trail_head, trail_count;
    ren_overt *trail_stage;
    /* water (dynamic quad) */
    GLuint water_vao, water_vbo;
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

/* ren_gl.c */
GLuint ren_program_build(const char *vs, const char *fs, ren_error *err);
void ren_omesh_make(ren_omesh *m, const ren_overt *v, size_t n);
void ren_omesh_free(ren_omesh *m);

#endif
