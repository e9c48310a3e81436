/* SPDX-License-Identifier: MIT
 * The scene's effects (issue 14; thesis III and VIII.C-D): their names and
 * switches, the light and water uniforms every 3-D program shares, the sea
 * surface (Snell's window and ripples from below, the sky's reflection
 * from above), marine snow round the eye, and the map's furniture drawn in
 * world coordinates (track, paths, markers, scale bar, legend).
 *
 * The water's numbers are a pilot's reading aid shaped like the physics,
 * not a radiometric model: sunlight falls off with depth per channel with
 * e-folding depths of 40 m (red), 120 m (green) and 200 m (blue) over an
 * ambient floor of 40 % (so the abyss stays readable), and along the line
 * of sight red is taken 2.2 times and blue 0.8 times as fast as the fog's
 * visibility says. */
#include "ren_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const float k_sun[3] = {1.0f / 40.0f, 1.0f / 120.0f, 1.0f / 200.0f};
static const float k_view[3] = {2.2f, 1.0f, 0.8f};
static const float sun_ambient = 0.40f;

/* ------------------------------------------------------------ names */

static const char *fx_names[REN_FX_COUNT] = {"sun",        "slope",    "contours",
                                             "detail",     "snow",     "absorption",
                                             "caustics",   "surface",  "lod"};

const char *ren_fx_name(ren_fx f) { return f >= 0 && f < REN_FX_COUNT ? fx_names[f] : "?"; }

ren_fx ren_fx_find(const char *name)
{
    for (int i = 0; i < REN_FX_COUNT; i++)
        if (strcmp(name, fx_names[i]) == 0)
            return (ren_fx)i;
    return REN_FX_COUNT;
}

int ren_fx_parse(const char *list, unsigned *out, char *err, size_t err_size)
{
    char buf[256];
    if (!list || strlen(list) >= sizeof buf) {
        snprintf(err, err_size, "effects list too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", list);
    unsigned fx = 0;
    int items = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        const bool minus = t[0] == '-';
        const char *name = minus ? t + 1 : t;
        unsigned bits;
        if (strcmp(name, "all") == 0)
            bits = REN_FX_ALL;
        else if (strcmp(name, "none") == 0)
            bits = REN_FX_ALL, fx = minus ? fx : 0;
        else {
            ren_fx f = ren_fx_find(name);
            if (f == REN_FX_COUNT) {
                char names[160] = "";
                for (int i = 0; i < REN_FX_COUNT; i++)
                    snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s",
                             i ? ", " : "", fx_names[i]);
                snprintf(err, err_size, "unknown effect '%s' (all, none, %s)", name, names);
                return -1;
            }
            bits = 1u << f;
        }
        if (strcmp(name, "none") != 0)
            fx = minus ? fx & ~bits : fx | bits;
        items++;
    }
    if (items == 0) {
        snprintf(err, err_size, "empty effects list (all, none or names joined by commas)");
        return -1;
    }
    *out = fx;
    return 0;
}

void ren_fx_format(unsigned fx, char *buf, size_t size)
{
    if (size == 0)
        return;
    buf[0] = '\0';
    if ((fx & REN_FX_ALL) == 0) {
        snprintf(buf, size, "none");
        return;
    }
    for (int i = 0; i < REN_FX_COUNT; i++)
        if (fx & (1u << i)) {
            size_t n = strlen(buf);
            snprintf(buf + n, size - n, "%s%s", n ? "," : "", fx_names[i]);
        }
}

/* ------------------------------------------------------------ uniforms */

static bool fx_on(const ren_scene *s, ren_fx f) { return (s->effects & (1u << f)) != 0; }

ren_rgba ren_water_colour(const ren_scene *s)
{
    ren_rgba c = s->water;
    if (!fx_on(s, REN_FX_SUN) || s->cam.ortho_half_h > 0)
        return c;
    const double d = s->cam.eye.z > 0 ? s->cam.eye.z : 0;
    float *ch[3] = {&c.r, &c.g, &c.b};
    for (int k = 0; k < 3; k++)
        *ch[k] *= sun_ambient + (1 - sun_ambient) * (float)exp(-k_sun[k] * d);
    return c;
}

void ren_set_common(const ren_prog *p, const ren_scene *s, const float *vp)
{
    glUniformMatrix4fv(p->u_vp, 1, GL_FALSE, vp);
    glUniform1f(p->u_cam_z, (float)s->cam.eye.z);
    glUniform1f(p->u_vis, (float)(s->visibility_m > 1 ? s->visibility_m : 1));
    const ren_rgba fog = ren_water_colour(s);
    glUniform3f(p->u_fog, fog.r, fog.g, fog.b);
    const unsigned fx = s->effects & REN_FX_ALL;
    glUniform1i(p->u_fx, (GLint)fx);
    glUniform1i(p->u_map, s->cam.ortho_half_h > 0 ? 1 : 0);
    if (fx_on(s, REN_FX_ABSORB))
        glUniform3f(p->u_kview, k_view[0], k_view[1], k_view[2]);
    else
        glUniform3f(p->u_kview, 1, 1, 1);
    glUniform3f(p->u_ksun, k_sun[0], k_sun[1], k_sun[2]);
    glUniform1f(p->u_amb, sun_ambient);
    /* The camera modulo the patterns' period, formed in double. */
    const double P = REN_PERIOD_M;
    glUniform3f(p->u_cam_mod, (float)(s->cam.eye.x - P * floor(s->cam.eye.x / P)),
                (float)(s->cam.eye.y - P * floor(s->cam.eye.y / P)), 0.0f);
    glUniform1f(p->u_time, (float)fmod(s->time_s, 3600.0));
    if (fx == 0) {
        /* The plain scene's light: from above, a little from the south-west. */
        const float l[3] = {0.35f, 0.25f, -0.90f};
        const float n = sqrtf(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
        glUniform3f(p->u_light, l[0] / n, l[1] / n, l[2] / n);
    } else {
        const float n = sqrtf(REN_SUN_X * REN_SUN_X + REN_SUN_Y * REN_SUN_Y + REN_SUN_Z * REN_SUN_Z);
        glUniform3f(p->u_light, REN_SUN_X / n, REN_SUN_Y / n, REN_SUN_Z / n);
    }
}

/* ------------------------------------------------------------ water surface */

static const char *vs_water = "#version 330 core\n"
                              "layout(location=0) in vec3 a_pos;\n"
                              "layout(location=2) in vec4 a_col;\n"
                              "uniform mat4 u_vp;\n"
                              "out vec3 v_rel; out vec4 v_col;\n"
                              "void main() { v_rel = a_pos; v_col = a_col;\n"
                              "  gl_Position = u_vp * vec4(a_pos, 1.0); }\n";
static const char *fs_water =
    "#version 330 core\n"
    "in vec3 v_rel; in vec4 v_col;\n"
    "uniform vec3 u_sky;\n" REN_GLSL_COMMON REN_GLSL_FX
    "out vec4 o_col;\n"
    "void main() {\n"
    "  if ((u_fx & FX_SURFACE) == 0) { o_col = vec4(fogged(v_col.rgb, v_rel), v_col.a); return; }\n"
    "  vec3 dir = normalize(v_rel);\n"
    "  vec2 w = v_rel.xy + u_cam_mod.xy;\n"
    "  vec2 p = w * (6.2831853 / 4096.0);\n"
    "  float t = u_time;\n"
    /* ripple slopes: three swells, periodic over the pattern period */
    "  vec2 k1 = vec2(1843.0, 777.0), k2 = vec2(-901.0, 2049.0), k3 = vec2(3301.0, -2203.0);\n"
    "  vec2 g = k1 * cos(dot(p, k1) + 1.7 * t) + 0.7 * k2 * cos(dot(p, k2) - 1.3 * t)\n"
    "         + 0.3 * k3 * cos(dot(p, k3) + 2.3 * t);\n"
    "  float blur = clamp(length(fwidth(w)) * 0.6, 0.0, 1.0);\n"
    "  g *= 0.035 * (6.2831853 / 4096.0) * (1.0 - blur);\n"
    "  vec3 n = normalize(vec3(g, -1.0));\n" /* up */
    "  float c = abs(dot(dir, n));\n"
    "  if (u_cam_z > 0.0) {\n"
    /* from below: the sky inside Snell's window (48.6 deg), the water's own
     * colour reflected outside it, the window's rim bright */
    "    float s2 = 1.0 - c * c;\n"
    "    float inside = 1.0 - smoothstep(0.50, 0.60, s2);\n"
    "    vec3 sun = sunlight(u_cam_z);\n"
    "    vec3 sky = u_sky * 1.25 * sun;\n"
    "    vec3 col = mix(u_fog * 0.8, sky, inside);\n"
    "    col += 0.25 * sun * smoothstep(0.48, 0.56, s2) * (1.0 - smoothstep(0.56, 0.62, s2));\n"
    "    o_col = vec4(fogged(col, v_rel), 0.92);\n"
    "  } else {\n"
    /* from above: Schlick's Fresnel between the water's body colour and the sky */
    "    float R = 0.02 + 0.98 * pow(1.0 - c, 5.0);\n"
    "    vec3 col = mix(vec3(0.06, 0.24, 0.32), u_sky, R);\n"
    "    o_col = vec4(col, mix(0.45, 0.95, R));\n"
    "  }\n"
    "}\n";

void ren_draw_water(ren_ctx *r, const ren_scene *s, const float *vp)
{
    const bool below = s->cam.eye.z > 0;
    const float ext = (float)(s->cam.far_m * 0.9);
    const float z = (float)(0.0 - s->cam.eye.z);
    const float col[4] = {below ? 0.55f : 0.10f, below ? 0.75f : 0.32f, below ? 0.85f : 0.45f,
                          below ? 0.75f : 0.55f};
    ren_overt q[6];
    const float xy[6][2] = {{-ext, -ext}, {ext, -ext}, {ext, ext}, {-ext, -ext}, {ext, ext}, {-ext, ext}};
    for (int i = 0; i < 6; i++)
        q[i] = (ren_overt){xy[i][0], xy[i][1], z, 0, 0, -1, col[0], col[1], col[2], col[3]};
    glUseProgram(r->water.id);
    ren_set_common(&r->water, s, vp);
    glUniform3f(r->water.u_sky, s->sky.r, s->sky.g, s->sky.b);
    glBindVertexArray(r->water_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->water_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof q, q);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    r->stats.draw_calls++;
    r->stats.triangles += 2;
}

/* ------------------------------------------------------------ marine snow */

/* Flakes fill a cube of SNOW_BOX metres round the eye. Each has a fixed
 * seed in the unit cube; the shader places it at the world point
 * seed * box + (a multiple of box) nearest the eye, i.e. the field is a
 * fixed lattice-periodic cloud in the world that the eye moves through:
 * flakes stream past as the vehicle moves and stay put when it stops. They
 * fade out near the cube's faces so none pops when it wraps. */
#define SNOW_COUNT 2400
#define SNOW_BOX 24.0
#define SNOW_SIZE_M 0.025

static const char *vs_snow =
    "#version 330 core\n"
    "layout(location=0) in vec3 a_seed;\n"
    "uniform mat4 u_vp; uniform vec3 u_snow_off; uniform float u_box; uniform float u_px;\n"
    "out vec3 v_rel; out float v_edge;\n"
    "void main() {\n"
    "  vec3 q = fract(a_seed - u_snow_off) - 0.5;\n" /* -0.5..0.5 round the eye */
    "  v_rel = q * u_box;\n"
    "  v_edge = max(abs(q.x), max(abs(q.y), abs(q.z)));\n"
    "  gl_Position = u_vp * vec4(v_rel, 1.0);\n"
    "  gl_PointSize = clamp(u_px / max(gl_Position.w, 0.05), 1.0, 7.0);\n"
    "}\n";
static const char *fs_snow =
    "#version 330 core\n"
    "in vec3 v_rel; in float v_edge;\n" REN_GLSL_COMMON
    "out vec4 o_col;\n"
    "void main() {\n"
    "  vec2 d = gl_PointCoord * 2.0 - 1.0;\n"
    "  float r2 = dot(d, d);\n"
    "  if (r2 > 1.0) discard;\n"
    "  float a = (1.0 - r2) * (1.0 - smoothstep(0.36, 0.5, v_edge));\n"
    "  vec3 c = vec3(0.85, 0.90, 0.88) * sunlight(v_rel.z + u_cam_z) + 0.12;\n"
    "  o_col = vec4(fogged(c, v_rel), 0.75 * a);\n"
    "}\n";

static uint32_t snow_hash(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

void ren_draw_snow(ren_ctx *r, const ren_scene *s, const float *vp)
{
    const double B = SNOW_BOX;
    const double ox = s->cam.eye.x / B, oy = s->cam.eye.y / B, oz = s->cam.eye.z / B;
    glUseProgram(r->snow.id);
    ren_set_common(&r->snow, s, vp);
    glUniform3f(r->snow.u_snow_off, (float)(ox - floor(ox)), (float)(oy - floor(oy)),
                (float)(oz - floor(oz)));
    glUniform1f(r->snow.u_box, (float)B);
    glUniform1f(r->snow.u_px, (float)(SNOW_SIZE_M * r->height / (2.0 * tan(s->cam.vfov / 2))));
    glEnable(GL_PROGRAM_POINT_SIZE);
    glBindVertexArray(r->snow_vao);
    glDrawArrays(GL_POINTS, 0, r->snow_count);
    glDisable(GL_PROGRAM_POINT_SIZE);
    r->stats.draw_calls++;
    r->stats.snow_points = (size_t)r->snow_count;
}

/* ------------------------------------------------------------ init */

int ren_fx_init(ren_ctx *r, ren_error *err)
{
    r->water.id = ren_program_build(vs_water, fs_water, err);
    if (!r->water.id)
        return -1;
    ren_locate(&r->water);
    r->snow.id = ren_program_build(vs_snow, fs_snow, err);
    if (!r->snow.id)
        return -1;
    ren_locate(&r->snow);
    float *seed = malloc(SNOW_COUNT * 3 * sizeof *seed);
    if (!seed) {
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return -1;
    }
    for (uint32_t i = 0; i < SNOW_COUNT * 3; i++)
        seed[i] = (float)(snow_hash(i * 2654435761u + 1990u) >> 8) * (1.0f / 16777216.0f);
    glGenVertexArrays(1, &r->snow_vao);
    glGenBuffers(1, &r->snow_vbo);
    glBindVertexArray(r->snow_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->snow_vbo);
    glBufferData(GL_ARRAY_BUFFER, SNOW_COUNT * 3 * sizeof *seed, seed, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), (void *)0);
    glBindVertexArray(0);
    free(seed);
    r->snow_count = SNOW_COUNT;
    return 0;
}

void ren_fx_fini(ren_ctx *r)
{
    if (r->water.id)
        glDeleteProgram(r->water.id);
    if (r->snow.id)
        glDeleteProgram(r->snow.id);
    if (r->snow_vao) {
        glDeleteVertexArrays(1, &r->snow_vao);
        glDeleteBuffers(1, &r->snow_vbo);
    }
    r->water.id = r->snow.id = 0;
    r->snow_vao = r->snow_vbo = 0;
}

/* ------------------------------------------------------------ the map */

bool ren_world_to_screen(const ren_ctx *r, const ren_camera *c, ren_pos p, float *x, float *y)
{
    /* The camera's basis in double (as ren_camera_vp forms it). */
    double f[3] = {c->fwd[0], c->fwd[1], c->fwd[2]}, u[3] = {c->up[0], c->up[1], c->up[2]};
    double s[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    double sn = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(sn > 0))
        return false;
    for (int k = 0; k < 3; k++)
        s[k] /= sn;
    /* up re-orthogonalised: u = s x f */
    u[0] = s[1] * f[2] - s[2] * f[1];
    u[1] = s[2] * f[0] - s[0] * f[2];
    u[2] = s[0] * f[1] - s[1] * f[0];
    const double d[3] = {p.x - c->eye.x, p.y - c->eye.y, p.z - c->eye.z};
    const double ds = d[0] * s[0] + d[1] * s[1] + d[2] * s[2];
    const double du = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
    const double df = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
    if (!(isfinite(ds) && isfinite(du) && isfinite(df)) || df < c->near_m || df > c->far_m)
        return false;
    const double aspect = (double)r->width / r->height;
    double nx, ny;
    if (c->ortho_half_h > 0) {
        nx = ds / (c->ortho_half_h * aspect);
        ny = du / c->ortho_half_h;
    } else {
        const double t = tan(c->vfov / 2);
        nx = ds / (df * t * aspect);
        ny = du / (df * t);
    }
    *x = (float)((nx + 1) * 0.5 * r->width);
    *y = (float)((1 - ny) * 0.5 * r->height);
    return true;
}

void ren_2d_polyline_world(ren_ctx *r, const ren_camera *c, const ren_pos *pts, int n,
                           float width, ren_rgba col)
{
    float px = 0, py = 0;
    bool have = false;
    for (int i = 0; i < n; i++) {
        float x, y;
        if (!ren_world_to_screen(r, c, pts[i], &x, &y)) {
            have = false;
            continue;
        }
        if (have)
            ren_2d_line(r, px, py, x, y, width, col);
        px = x, py = y, have = true;
    }
}

void ren_2d_trail(ren_ctx *r, const ren_camera *c, float width, ren_rgba col)
{
    const int n = r->def.trail_points;
    float px = 0, py = 0;
    bool have = false;
    for (int i = 0; i < r->trail_count; i++) {
        float x, y;
        if (!ren_world_to_screen(r, c, r->trail[(r->trail_head + i) % n], &x, &y)) {
            have = false;
            continue;
        }
        if (have && ((x - px) * (x - px) + (y - py) * (y - py) >= 4.0f || i + 1 == r->trail_count)) {
            ren_2d_line(r, px, py, x, y, width, col);
            px = x, py = y;
        } else if (!have) {
            px = x, py = y, have = true;
        }
    }
}

void ren_2d_marker_world(ren_ctx *r, const ren_camera *c, ren_pos p, ren_marker kind,
                         float size_px, double heading, ren_rgba col)
{
    float x, y;
    if (!ren_world_to_screen(r, c, p, &x, &y))
        return;
    const float h = size_px / 2;
    switch (kind) {
    case REN_MARK_DOT:
        ren_2d_rect(r, x - h, y - h, size_px, size_px, col);
        break;
    case REN_MARK_RING: {
        const int seg = 16;
        for (int i = 0; i < seg; i++) {
            double a0 = 2 * DYN_PI * i / seg, a1 = 2 * DYN_PI * (i + 1) / seg;
            ren_2d_line(r, x + h * (float)cos(a0), y + h * (float)sin(a0), x + h * (float)cos(a1),
                        y + h * (float)sin(a1), 2.0f, col);
        }
        break;
    }
    case REN_MARK_CROSS:
        ren_2d_line(r, x - h, y - h, x + h, y + h, 2.0f, col);
        ren_2d_line(r, x - h, y + h, x + h, y - h, 2.0f, col);
        break;
    case REN_MARK_ARROW: {
        /* The heading as the screen shows it: project a point ahead. */
        float ax, ay;
        const ren_pos q = {p.x + cos(heading), p.y + sin(heading), p.z};
        double dx = 0, dy = -1;
        if (ren_world_to_screen(r, c, q, &ax, &ay)) {
            dx = ax - x, dy = ay - y;
            double l = sqrt(dx * dx + dy * dy);
            if (l > 1e-9)
                dx /= l, dy /= l;
            else
                dx = 0, dy = -1;
        }
        const float fx = (float)dx, fy = (float)dy, sx = -fy, sy = fx;
        const float tipx = x + fx * h * 1.4f, tipy = y + fy * h * 1.4f;
        const float lx = x - fx * h + sx * h * 0.8f, ly = y - fy * h + sy * h * 0.8f;
        const float rx = x - fx * h - sx * h * 0.8f, ry = y - fy * h - sy * h * 0.8f;
        const ren_rgba dark = {0, 0, 0, col.a * 0.8f};
        ren_2d_line(r, tipx, tipy, lx, ly, 4.0f, dark);
        ren_2d_line(r, tipx, tipy, rx, ry, 4.0f, dark);
        ren_2d_line(r, tipx, tipy, lx, ly, 2.0f, col);
        ren_2d_line(r, tipx, tipy, rx, ry, 2.0f, col);
        ren_2d_line(r, lx, ly, x - fx * h * 0.4f, y - fy * h * 0.4f, 2.0f, col);
        ren_2d_line(r, rx, ry, x - fx * h * 0.4f, y - fy * h * 0.4f, 2.0f, col);
        break;
    }
    }
}

/* The round number (1, 2 or 5 times a power of ten) at or below v. */
static double nice_below(double v)
{
    if (!(v > 0))
        return 0;
    const double p = pow(10.0, floor(log10(v)));
    const double m = v / p;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

double ren_contour_interval(const ren_ctx *r, const ren_camera *c)
{
    if (!(c->ortho_half_h > 0))
        return 10.0;
    /* About one contour per 5 m of depth per 3 m/pixel... in short: the
     * interval grows with the map's scale, 10 m at 1 m/pixel. */
    const double mpp = 2.0 * c->ortho_half_h / r->height;
    double i = nice_below(mpp * 8.0);
    return i < 5 ? 5 : i;
}

double ren_2d_scale_bar(ren_ctx *r, const ren_camera *c, float x, float y, float max_w,
                        ren_rgba col)
{
    if (!(c->ortho_half_h > 0) || !(max_w > 4))
        return 0;
    const double mpp = 2.0 * c->ortho_half_h / r->height;
    const double len = nice_below(mpp * max_w);
    const float w = (float)(len / mpp);
    const ren_rgba shade = {0, 0, 0, 0.55f};
    const int lh = ren_text_height(r);
    ren_2d_rect(r, x - 4, y - 10 - (float)lh, w + 8 + 60, (float)lh + 14, shade);
    ren_2d_rect(r, x, y - 6, w, 4, col);
    ren_2d_rect(r, x, y - 10, 2, 10, col);
    ren_2d_rect(r, x + w / 2 - 1, y - 8, 2, 6, col);
    ren_2d_rect(r, x + w - 2, y - 10, 2, 10, col);
    char buf[32];
    if (len >= 1000)
        snprintf(buf, sizeof buf, "%g km", len / 1000);
    else
        snprintf(buf, sizeof buf, "%g m", len);
    ren_2d_text(r, x + w + 6, y - 4 - (float)lh, buf, col);
    return len;
}

void ren_2d_legend(ren_ctx *r, float x, float y, float w, float h, float ramp_min,
                   float ramp_max, ren_rgba col)
{
    ren_2d_ramp(r, x, y, w, h);
    if (!(ramp_max > ramp_min))
        return;
    /* Ticks at round depths; the ramp is t = sqrt((d - min) / (max - min)). */
    const double span = ramp_max - ramp_min;
    const double steps[] = {0.0, 1.0 / 64, 1.0 / 16, 0.25, 0.5625, 1.0};
    float last_end = -1e9f;
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        double d = ramp_min + steps[i] * span;
        if (i > 0 && i + 1 < sizeof steps / sizeof steps[0])
            d = nice_below(d);
        if (d < ramp_min)
            continue;
        const float t = (float)sqrt((d - ramp_min) / span);
        const float tx = x + w * (t > 1 ? 1 : t);
        char buf[24];
        snprintf(buf, sizeof buf, "%.0f", d);
        const float tw = ren_text_width(r, buf);
        float lx = tx - tw / 2;
        if (lx < x)
            lx = x;
        if (lx + tw > x + w + 30)
            lx = x + w + 30 - tw;
        if (lx < last_end + 6)
            continue;
        ren_2d_rect(r, tx - 0.5f, y + h, 1, 4, col);
        ren_2d_text(r, lx, y + h + 4, buf, col);
        last_end = lx + tw;
    }
}
