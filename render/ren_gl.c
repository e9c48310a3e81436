/* SPDX-License-Identifier: MIT
 * The render context: backends (a current GL context, headless EGL on
 * Mesa's surfaceless platform into an FBO, or no GL at all), the shader
 * programs, the 2-D batch of the panels, and pixels out. */
#include "ren_internal.h"

#include "fio.h"

#include <epoxy/egl.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_ASSERT(x) ((void)0)
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

ren_def ren_default_def(void)
{
    ren_def d;
    memset(&d, 0, sizeof d);
    d.cookie = REN_DEF_COOKIE;
    d.backend = REN_BACKEND_CURRENT;
    d.width = 1280;
    d.height = 720;
    d.font = "DejaVu Sans:style=Book";
    d.font_px = 14;
    d.text = true;
    d.terrain_verts = 65536;
    d.terrain_tris = 131072;
    d.trail_points = 4096;
    return d;
}

/* ------------------------------------------------------------ programs */

static const char *vs_2d = "#version 330 core\n"
                           "layout(location=0) in vec2 a_pos;\n"
                           "layout(location=1) in vec2 a_uv;\n"
                           "layout(location=2) in vec4 a_col;\n"
                           "uniform vec2 u_screen;\n"
                           "out vec2 v_uv; out vec4 v_col;\n"
                           "void main() {\n"
                           "  v_uv = a_uv; v_col = a_col;\n"
                           "  gl_Position = vec4(a_pos.x / u_screen.x * 2.0 - 1.0,\n"
                           "                     1.0 - a_pos.y / u_screen.y * 2.0, 0.0, 1.0);\n"
                           "}\n";
static const char *fs_2d = "#version 330 core\n"
                           "in vec2 v_uv; in vec4 v_col;\n"
                           "uniform sampler2D u_tex;\n"
                           "out vec4 o_col;\n"
                           "void main() { o_col = vec4(v_col.rgb, v_col.a * texture(u_tex, v_uv).r); }\n";

static GLuint compile(GLenum kind, const char *const *src, ren_error *err)
{
    GLsizei n = 0;
    while (src[n])
        n++;
    GLuint s = glCreateShader(kind);
    glShaderSource(s, n, (const GLchar *const *)src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[400];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        snprintf(err->msg, sizeof err->msg, "shader: %s compile failed: %s",
                 kind == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
        glDeleteShader(s);
        return 0;
    }
    return s;
}

GLuint ren_program_build(const char *vs, const char *fs, ren_error *err)
{
    const char *const v[2] = {vs, NULL}, *const f[2] = {fs, NULL};
    return ren_program_build_v(v, f, err);
}

GLuint ren_program_build_v(const char *const *vs, const char *const *fs, ren_error *err)
{
    GLuint v = compile(GL_VERTEX_SHADER, vs, err);
    if (!v)
        return 0;
    GLuint f = compile(GL_FRAGMENT_SHADER, fs, err);
    if (!f) {
        glDeleteShader(v);
        return 0;
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[400];
        glGetProgramInfoLog(p, sizeof log, NULL, log);
        snprintf(err->msg, sizeof err->msg, "shader: link failed: %s", log);
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

void ren_omesh_make(ren_omesh *m, const ren_overt *v, size_t n)
{
    if (!m->vao) {
        glGenVertexArrays(1, &m->vao);
        glGenBuffers(1, &m->vbo);
    }
    glBindVertexArray(m->vao);
    glBindBuffer(GL_ARRAY_BUFFER, m->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(n * sizeof *v), v, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)0);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(6 * sizeof(float)));
    glBindVertexArray(0);
    m->count = (GLsizei)n;
}

void ren_omesh_free(ren_omesh *m)
{
    if (m->vao) {
        glDeleteVertexArrays(1, &m->vao);
        glDeleteBuffers(1, &m->vbo);
    }
    memset(m, 0, sizeof *m);
}

/* ------------------------------------------------------------ headless */

static int egl_start(ren_ctx *r, ren_error *err)
{
    EGLDisplay dpy =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (dpy == EGL_NO_DISPLAY) {
        snprintf(err->msg, sizeof err->msg, "headless: no EGL surfaceless display");
        return -1;
    }
    EGLint major, minor;
    if (!eglInitialize(dpy, &major, &minor)) {
        snprintf(err->msg, sizeof err->msg, "headless: eglInitialize failed (0x%x)", eglGetError());
        return -1;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        snprintf(err->msg, sizeof err->msg, "headless: eglBindAPI(OpenGL) failed");
        eglTerminate(dpy);
        return -1;
    }
    /* We draw into our own FBO, so no surface config is needed: prefer
     * EGL_KHR_no_config_context, else any config that renders OpenGL. */
    EGLConfig cfg = EGL_NO_CONFIG_KHR;
    if (!epoxy_has_egl_extension(dpy, "EGL_KHR_no_config_context") &&
        !epoxy_has_egl_extension(dpy, "EGL_MESA_configless_context")) {
        const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_NONE};
        EGLint ncfg = 0;
        if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg) || ncfg < 1) {
            snprintf(err->msg, sizeof err->msg, "headless: no EGL config for OpenGL");
            eglTerminate(dpy);
            return -1;
        }
    }
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (ctx == EGL_NO_CONTEXT) {
        snprintf(err->msg, sizeof err->msg, "headless: no GL 3.3 core context (0x%x)",
                 eglGetError());
        eglTerminate(dpy);
        return -1;
    }
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        snprintf(err->msg, sizeof err->msg, "headless: eglMakeCurrent failed (0x%x)",
                 eglGetError());
        eglDestroyContext(dpy, ctx);
        eglTerminate(dpy);
        return -1;
    }
    r->egl_display = dpy;
    r->egl_context = ctx;
    return 0;
}

static int fbo_make(ren_ctx *r, ren_error *err)
{
    if (!r->fbo) {
        glGenFramebuffers(1, &r->fbo);
        glGenRenderbuffers(1, &r->fbo_colour);
        glGenRenderbuffers(1, &r->fbo_depth);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, r->fbo_colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, r->width, r->height);
    glBindRenderbuffer(GL_RENDERBUFFER, r->fbo_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, r->width, r->height);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->fbo_colour);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->fbo_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        if (err)
            snprintf(err->msg, sizeof err->msg, "headless: framebuffer %dx%d incomplete",
                     r->width, r->height);
        return -1;
    }
    return 0;
}

static int pixels_alloc(ren_ctx *r)
{
    size_t need = (size_t)r->width * (size_t)r->height * 4;
    if (need <= r->pixels_size)
        return 0;
    free(r->pixels);
    free(r->pixels_flip);
    r->pixels = malloc(need);
    r->pixels_flip = malloc(need);
    r->pixels_size = r->pixels && r->pixels_flip ? need : 0;
    return r->pixels_size ? 0 : -1;
}

/* ------------------------------------------------------------ create */

static int gl_init(ren_ctx *r, ren_error *err)
{
    if (epoxy_gl_version() < 33) {
        snprintf(err->msg, sizeof err->msg, "GL 3.3 core needed, the context has %d.%d",
                 epoxy_gl_version() / 10, epoxy_gl_version() % 10);
        return -1;
    }
    snprintf(r->info, sizeof r->info, "%s, OpenGL %s", (const char *)glGetString(GL_RENDERER),
             (const char *)glGetString(GL_VERSION));
    r->flat2d.id = ren_program_build(vs_2d, fs_2d, err);
    if (!r->flat2d.id)
        return -1;
    r->flat2d.u_screen = glGetUniformLocation(r->flat2d.id, "u_screen");
    r->flat2d.u_tex = glGetUniformLocation(r->flat2d.id, "u_tex");
    uint8_t *atlas = calloc(REN_ATLAS * REN_ATLAS, 1);
    if (!atlas) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return -1;
    }
    int rc = ren_text_init(r, atlas, err);
    if (rc == 0) {
        glGenTextures(1, &r->atlas);
        glBindTexture(GL_TEXTURE_2D, r->atlas);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, REN_ATLAS, REN_ATLAS, 0, GL_RED, GL_UNSIGNED_BYTE,
                     atlas);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    free(atlas);
    if (rc != 0)
        return -1;
    glGenVertexArrays(1, &r->b2_vao);
    glGenBuffers(1, &r->b2_vbo);
    glBindVertexArray(r->b2_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->b2_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(REN_2D_CAP * sizeof(ren_v2)), NULL,
                 GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(ren_v2), (void *)0);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(ren_v2), (void *)(2 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ren_v2),
                          (void *)(4 * sizeof(float)));
    glBindVertexArray(0);
    return ren_scene_init(r, err);
}

ren_ctx *ren_create(const ren_def *def, ren_error *err)
{
    ren_error dummy;
    if (!err)
        err = &dummy;
    err->msg[0] = '\0';
    if (!def || def->cookie != REN_DEF_COOKIE) {
        snprintf(err->msg, sizeof err->msg, "ren_create: def not from ren_default_def()");
        return NULL;
    }
    if (def->width < 1 || def->height < 1 || def->width > 16384 || def->height > 16384 ||
        def->backend < 0 || def->backend >= REN_BACKEND_COUNT) {
        snprintf(err->msg, sizeof err->msg, "ren_create: bad size %dx%d or backend",
                 def->width, def->height);
        return NULL;
    }
    ren_ctx *r = calloc(1, sizeof *r);
    if (!r) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return NULL;
    }
    r->def = *def;
    if (r->def.font_px < 6)
        r->def.font_px = 14;
    if (r->def.trail_points < 2)
        r->def.trail_points = 4096;
    r->backend = def->backend;
    r->width = def->width;
    r->height = def->height;
    r->b2 = malloc(REN_2D_CAP * sizeof *r->b2);
    r->trail = malloc((size_t)r->def.trail_points * sizeof *r->trail);
    r->trail_stage = malloc((size_t)r->def.trail_points * sizeof *r->trail_stage);
    if (!r->b2 || !r->trail || !r->trail_stage || pixels_alloc(r) != 0) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        ren_destroy(r);
        return NULL;
    }
    if (r->backend == REN_BACKEND_NULL) {
        snprintf(r->info, sizeof r->info, "null");
        r->line_h = r->def.font_px + 4;
        return r;
    }
    if (r->backend == REN_BACKEND_HEADLESS && egl_start(r, err) != 0) {
        ren_destroy(r);
        return NULL;
    }
    if (gl_init(r, err) != 0 ||
        (r->backend == REN_BACKEND_HEADLESS && fbo_make(r, err) != 0)) {
        ren_destroy(r);
        return NULL;
    }
    return r;
}

void ren_destroy(ren_ctx *r)
{
    if (!r)
        return;
    if (r->backend != REN_BACKEND_NULL && (r->backend == REN_BACKEND_CURRENT || r->egl_context)) {
        ren_scene_fini(r);
        if (r->flat2d.id)
            glDeleteProgram(r->flat2d.id);
        if (r->atlas)
            glDeleteTextures(1, &r->atlas);
        if (r->b2_vao) {
            glDeleteVertexArrays(1, &r->b2_vao);
            glDeleteBuffers(1, &r->b2_vbo);
        }
        if (r->fbo) {
            glDeleteFramebuffers(1, &r->fbo);
            glDeleteRenderbuffers(1, &r->fbo_colour);
            glDeleteRenderbuffers(1, &r->fbo_depth);
        }
    }
    if (r->egl_context) {
        eglMakeCurrent(r->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(r->egl_display, r->egl_context);
        /* The display is process-wide and stays initialised: terminating it
         * makes Mesa unload its driver, only to load it again for the next
         * context (and leaves LeakSanitizer with frames of an unloaded
         * module that no suppression can name). */
        eglReleaseThread();
    }
    free(r->b2);
    free(r->trail);
    free(r->trail_stage);
    free(r->ter_stage);
    free(r->pixels);
    free(r->pixels_flip);
    free(r);
}

const char *ren_info(const ren_ctx *r) { return r->info; }
ren_backend ren_backend_of(const ren_ctx *r) { return r->backend; }
ren_stats ren_get_stats(const ren_ctx *r) { return r->stats; }

void ren_size(const ren_ctx *r, int *w, int *h)
{
    *w = r->width;
    *h = r->height;
}

void ren_resize(ren_ctx *r, int width, int height)
{
    if (width < 1 || height < 1 || (width == r->width && height == r->height))
        return;
    r->width = width;
    r->height = height;
    pixels_alloc(r);
    if (r->backend == REN_BACKEND_HEADLESS)
        fbo_make(r, NULL);
}

void ren_frame_end(ren_ctx *r)
{
    r->stats.frames++;
    if (r->backend == REN_BACKEND_NULL)
        return;
    if (r->backend == REN_BACKEND_HEADLESS)
        glFinish();
    else
        glFlush();
}

/* ------------------------------------------------------------ 2-D batch */

static void b2_flush(ren_ctx *r)
{
    if (r->b2_count == 0 || r->backend == REN_BACKEND_NULL) {
        r->b2_count = 0;
        return;
    }
    glUseProgram(r->flat2d.id);
    glUniform2f(r->flat2d.u_screen, (float)r->width, (float)r->height);
    glUniform1i(r->flat2d.u_tex, 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->atlas);
    glBindVertexArray(r->b2_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->b2_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)((size_t)r->b2_count * sizeof(ren_v2)), r->b2);
    glDrawArrays(GL_TRIANGLES, 0, r->b2_count);
    r->stats.draw_calls++;
    r->b2_count = 0;
}

void ren_2d_begin(ren_ctx *r)
{
    r->in_2d = true;
    r->b2_count = 0;
    if (r->backend == REN_BACKEND_NULL)
        return;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glViewport(0, 0, r->width, r->height);
}

void ren_2d_end(ren_ctx *r)
{
    b2_flush(r);
    r->in_2d = false;
}

static inline uint8_t u8(float v)
{
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    return (uint8_t)(v * 255.0f + 0.5f);
}

static void quad_uv(ren_ctx *r, float x0, float y0, float x1, float y1, float u0, float v0,
                    float u1, float v1, ren_rgba c)
{
    if (r->b2_count + 6 > REN_2D_CAP)
        b2_flush(r);
    uint8_t col[4] = {u8(c.r), u8(c.g), u8(c.b), u8(c.a)};
    ren_v2 q[4] = {{x0, y0, u0, v0, {0}}, {x1, y0, u1, v0, {0}}, {x1, y1, u1, v1, {0}},
                   {x0, y1, u0, v1, {0}}};
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++) {
        ren_v2 v = q[order[i]];
        memcpy(v.rgba, col, 4);
        r->b2[r->b2_count++] = v;
    }
    r->stats.triangles += 2;
}

/* A quad with four arbitrary corners (lines of any direction). */
static void quad4(ren_ctx *r, const float p[8], ren_rgba c)
{
    if (r->b2_count + 6 > REN_2D_CAP)
        b2_flush(r);
    uint8_t col[4] = {u8(c.r), u8(c.g), u8(c.b), u8(c.a)};
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++) {
        ren_v2 v = {p[2 * order[i]], p[2 * order[i] + 1], r->white_u, r->white_v, {0}};
        memcpy(v.rgba, col, 4);
        r->b2[r->b2_count++] = v;
    }
    r->stats.triangles += 2;
}

void ren_2d_rect(ren_ctx *r, float x, float y, float w, float h, ren_rgba c)
{
    quad_uv(r, x, y, x + w, y + h, r->white_u, r->white_v, r->white_u, r->white_v, c);
}

void ren_2d_frame(ren_ctx *r, float x, float y, float w, float h, float width, ren_rgba c)
{
    ren_2d_rect(r, x, y, w, width, c);
    ren_2d_rect(r, x, y + h - width, w, width, c);
    ren_2d_rect(r, x, y + width, width, h - 2 * width, c);
    ren_2d_rect(r, x + w - width, y + width, width, h - 2 * width, c);
}

void ren_2d_line(ren_ctx *r, float x0, float y0, float x1, float y1, float width, ren_rgba c)
{
    float dx = x1 - x0, dy = y1 - y0, len = sqrtf(dx * dx + dy * dy);
    if (!(len > 1e-6f) || !isfinite(len))
        return;
    float nx = -dy / len * width * 0.5f, ny = dx / len * width * 0.5f;
    const float p[8] = {x0 + nx, y0 + ny, x1 + nx, y1 + ny, x1 - nx, y1 - ny, x0 - nx, y0 - ny};
    quad4(r, p, c);
}

void ren_2d_strip(ren_ctx *r, float x, float y, float w, float h, const float *s, int n,
                  int head, float lo, float hi, ren_rgba c)
{
    if (n < 2 || !(hi > lo))
        return;
    float px = 0, py = 0;
    bool have = false;
    for (int i = 0; i < n; i++) {
        float v = s[(head + i) % n];
        if (!isfinite(v)) {
            have = false;
            continue;
        }
        float t = (v - lo) / (hi - lo);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        float qx = x + w * (float)i / (float)(n - 1), qy = y + h - t * h;
        if (have)
            ren_2d_line(r, px, py, qx, qy, 1.5f, c);
        px = qx;
        py = qy;
        have = true;
    }
}

void ren_2d_ramp(ren_ctx *r, float x, float y, float w, float h)
{
    const int steps = 32;
    for (int i = 0; i < steps; i++) {
        float rgb[3];
        ren_ramp_colour(((float)i + 0.5f) / steps, rgb);
        ren_2d_rect(r, x + w * (float)i / steps, y, w / steps + 0.5f, h, ren_rgb(rgb[0], rgb[1], rgb[2]));
    }
}

float ren_2d_text(ren_ctx *r, float x, float y, const char *text, ren_rgba c)
{
    if (!r->have_font)
        return 0;
    float pen = x;
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        int ch = (*p >= 32 && *p < 127) ? *p : '?';
        const ren_glyph *g = &r->glyph[ch - 32];
        if (g->w > 0)
            quad_uv(r, pen, y, pen + (float)g->w, y + (float)g->h, g->u0, g->v0, g->u1, g->v1, c);
        pen += (float)g->advance;
    }
    return pen - x;
}

/* ------------------------------------------------------------ pixels */

int ren_read_pixels(ren_ctx *r, uint8_t *rgba, size_t size)
{
    size_t need = (size_t)r->width * (size_t)r->height * 4;
    if (r->backend == REN_BACKEND_NULL || size < need)
        return -1;
    if (r->backend == REN_BACKEND_HEADLESS) {
        glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo);
        glReadBuffer(GL_COLOR_ATTACHMENT0);
    } else {
        glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
        glReadBuffer(GL_BACK);
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, r->width, r->height, GL_RGBA, GL_UNSIGNED_BYTE, r->pixels);
    const size_t row = (size_t)r->width * 4;
    for (int y = 0; y < r->height; y++)
        memcpy(rgba + (size_t)y * row, r->pixels + (size_t)(r->height - 1 - y) * row, row);
    return 0;
}

static void png_to_file(void *f, void *data, int size)
{
    /* A short write sets the stream's error flag, which fio_commit checks. */
    if (size > 0)
        (void)fwrite(data, 1, (size_t)size, f);
}

int ren_screenshot(ren_ctx *r, const char *path, ren_error *err)
{
    ren_error dummy;
    if (!err)
        err = &dummy;
    if (ren_read_pixels(r, r->pixels_flip, r->pixels_size) != 0) {
        snprintf(err->msg, sizeof err->msg, "%s: no pixels to write (null backend)", path);
        return -1;
    }
    /* Opaque: the window's alpha is whatever blending left. */
    const size_t n = (size_t)r->width * (size_t)r->height;
    for (size_t i = 0; i < n; i++)
        r->pixels_flip[i * 4 + 3] = 255;
    /* Through a temporary file renamed into place: never a half PNG. */
    fio_file out;
    if (fio_open(&out, path) != 0) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot write the PNG: %s", path,
                 strerror(errno));
        return -1;
    }
    if (!stbi_write_png_to_func(png_to_file, out.f, r->width, r->height, 4, r->pixels_flip,
                                r->width * 4) ||
        fio_commit(&out) != 0) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot write the PNG: %s", path,
                 strerror(errno));
        fio_abort(&out);
        return -1;
    }
    return 0;
}
