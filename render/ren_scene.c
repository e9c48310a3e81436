/* SPDX-License-Identifier: MIT
 * The 3-D scene: cameras and views, the terrain mesh, the vehicle (hull of
 * revolution from its stations, fins, propellers), the NPS pool, the water
 * surface, underwater fog and the trail.
 *
 * Precision: the world is double (the bay is 307 km across); every object's
 * transform is formed in double relative to the camera and only then turned
 * into float, so the GPU never sees a large coordinate. */
#include "ren_internal.h"

#include <cglm/cglm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------ shaders */

static const char *vs_terrain = "#version 330 core\n"
                                "layout(location=0) in vec3 a_pos;\n"
                                "layout(location=1) in vec3 a_nrm;\n"
                                "uniform mat4 u_vp; uniform vec3 u_offset;\n"
                                "out vec3 v_rel; out vec3 v_nrm;\n"
                                "void main() {\n"
                                "  v_rel = a_pos + u_offset; v_nrm = a_nrm;\n"
                                "  gl_Position = u_vp * vec4(v_rel, 1.0);\n"
                                "}\n";
/* The terrain: elevation colour, then (each an effect) slope, detail,
 * contours, the light (the sun through the water, or the map's hillshade),
 * caustics, and the fog. With every effect off it is the plain scene: the
 * ramp under one fixed light. */
static const char *const fs_terrain[] = {
    "#version 330 core\n"
    "in vec3 v_rel; in vec3 v_nrm;\n"
    "uniform int u_mode; uniform float u_rmin; uniform float u_rmax;\n"
    "uniform vec3 u_ramp[8]; uniform vec3 u_light; uniform float u_contour;\n",
    REN_GLSL_COMMON, REN_GLSL_FX,
    "out vec4 o_col;\n"
    "vec3 ramp(float t) { t = clamp(t, 0.0, 1.0) * 7.0; int i = min(int(t), 6);\n"
    "  return mix(u_ramp[i], u_ramp[i + 1], t - float(i)); }\n"
    /* a lattice hash, periodic over n cells */
    "float hash2(vec2 i, float n) {\n"
    "  uvec2 u = uvec2(mod(i, n));\n"
    "  uint h = u.x * 374761393u + u.y * 668265263u;\n"
    "  h = (h ^ (h >> 13u)) * 1274126177u; h ^= h >> 16u;\n"
    "  return float(h & 65535u) * (1.0 / 65535.0);\n"
    "}\n"
    "float vnoise(vec2 p, float n) {\n"
    "  vec2 i = floor(p); vec2 f = p - i; f = f * f * (3.0 - 2.0 * f);\n"
    "  return mix(mix(hash2(i, n), hash2(i + vec2(1.0, 0.0), n), f.x),\n"
    "             mix(hash2(i + vec2(0.0, 1.0), n), hash2(i + vec2(1.0, 1.0), n), f.x), f.y);\n"
    "}\n"
    /* sediment mottling at 16, 4 and 1 m, each octave faded out before its
     * cells shrink under a few pixels (no shimmer) */
    "float detail(vec2 w) {\n"
    "  float px = length(fwidth(w));\n"
    "  float s = 0.0;\n"
    "  float a = 1.0 - smoothstep(2.0, 6.0, px);\n"
    "  if (a > 0.0) s += a * (vnoise(w * (1.0 / 16.0), 256.0) - 0.5);\n"
    "  float b = 1.0 - smoothstep(0.5, 1.5, px);\n"
    "  if (b > 0.0) s += 0.8 * b * (vnoise(w * 0.25, 1024.0) - 0.5);\n"
    "  float c = 1.0 - smoothstep(0.12, 0.4, px);\n"
    "  if (c > 0.0) s += 0.6 * c * (vnoise(w, 4096.0) - 0.5);\n"
    "  return s;\n"
    "}\n"
    "float contour(float depth, float step) {\n"
    "  float q = depth / step;\n"
    "  float fw = max(fwidth(q), 1e-4);\n"
    "  float line = 1.0 - min(abs(fract(q - 0.5) - 0.5) / fw, 1.0);\n"
    "  return line * (1.0 - smoothstep(0.15, 0.45, fw));\n" /* too dense: let go */
    "}\n",
    "void main() {\n"
    "  float depth = v_rel.z + u_cam_z;\n"
    "  vec3 n = normalize(v_nrm);\n"
    "  vec2 w = v_rel.xy + u_cam_mod.xy;\n"
    "  vec3 c;\n"
    "  if (u_mode == 2) { o_col = vec4(0.05, 0.08, 0.10, 1.0); return; }\n"
    "  if (depth < 0.0) c = mix(vec3(0.42, 0.55, 0.25), vec3(0.55, 0.45, 0.32), clamp(-depth / 300.0, 0.0, 1.0));\n"
    "  else if (u_mode == 0) c = ramp(sqrt(max(depth - u_rmin, 0.0) / max(u_rmax - u_rmin, 1e-3)));\n"
    "  else c = vec3(0.76, 0.70, 0.52);\n"
    "  if (u_fx == 0) {\n" /* the plain scene (bench frames's baseline) */
    "    if (u_mode == 0 && depth >= 0.0) c *= 1.0 - 0.35 * contour(depth, 10.0);\n"
    "    float diff = max(dot(n, u_light), 0.0);\n"
    "    o_col = vec4(fogged(c * (0.30 + 0.75 * diff), v_rel), 1.0);\n"
    "    return;\n"
    "  }\n"
    "  float steep = length(n.xy);\n" /* sin(slope) */
    "  vec3 nl = n;\n" /* the normal the light sees */
    "  if ((u_fx & FX_SLOPE) != 0) {\n"
    /* walls tinted as bare rock and darkened; the light sees the relief
     * exaggerated 2.5 times, so a 10 deg canyon wall reads from afar */
    "    float k = smoothstep(0.06, 0.40, steep);\n"
    "    c = mix(c, vec3(0.50, 0.44, 0.38) * (0.7 + 0.3 * c.g), 0.55 * k) * (1.0 - (u_map != 0 ? 0.0 : 0.25) * k);\n"
    "    nl = normalize(vec3(n.xy * 2.5, n.z));\n"
    "  }\n"
    "  if ((u_fx & FX_DETAIL) != 0 && u_map == 0) c *= 1.0 + 0.45 * detail(w);\n"
    "  if ((u_fx & FX_CONTOURS) != 0 && depth >= 0.0) {\n"
    "    float minor = contour(depth, u_contour), major = contour(depth, 5.0 * u_contour);\n"
    "    c *= 1.0 - 0.22 * minor - 0.30 * major;\n"
    "  }\n"
    "  vec3 lit;\n"
    "  if (u_map != 0) {\n" /* hillshade, relief exaggerated 3x, never black */
    "    vec3 ne = normalize(vec3(n.xy * 3.0, n.z));\n"
    "    float hs = max(dot(ne, vec3(0.5, -0.5, -0.7071)), 0.0);\n"
    "    lit = c * (0.58 + 0.60 * hs);\n"
    "  } else if ((u_fx & FX_SUN) != 0) {\n"
    "    float diff = max(dot(nl, u_light), 0.0);\n"
    "    vec3 sun = sunlight(depth);\n"
    "    float caus = (u_fx & FX_CAUSTICS) != 0 && depth < 40.0 ? caustic(w, depth) * max(-n.z, 0.0) : 0.0;\n"
    "    lit = c * (0.22 * sun + sun * (0.95 * diff) * (1.0 + 1.4 * caus));\n"
    "  } else {\n"
    "    float diff = max(dot(nl, u_light), 0.0);\n"
    "    lit = c * (0.30 + 0.75 * diff);\n"
    "  }\n"
    "  o_col = vec4(fogged(lit, v_rel), 1.0);\n"
    "}\n",
    NULL};

static const char *vs_object = "#version 330 core\n"
                               "layout(location=0) in vec3 a_pos;\n"
                               "layout(location=1) in vec3 a_nrm;\n"
                               "layout(location=2) in vec4 a_col;\n"
                               "uniform mat4 u_vp; uniform mat4 u_model;\n"
                               "out vec3 v_rel; out vec3 v_nrm; out vec4 v_col;\n"
                               "void main() {\n"
                               "  vec4 w = u_model * vec4(a_pos, 1.0);\n"
                               "  v_rel = w.xyz; v_nrm = mat3(u_model) * a_nrm; v_col = a_col;\n"
                               "  gl_Position = u_vp * w;\n"
                               "}\n";
/* Objects (vehicle, pool, trail): lit from both sides; with the sun the
 * light is the depth's, with caustics on faces turned up near the surface. */
static const char *fs_object = "#version 330 core\n"
                               "in vec3 v_rel; in vec3 v_nrm; in vec4 v_col;\n"
                               "uniform vec3 u_light; uniform int u_lit; uniform vec4 u_tint;\n" REN_GLSL_COMMON
                               REN_GLSL_FX
                               "out vec4 o_col;\n"
                               "void main() {\n"
                               "  vec4 c = v_col * u_tint;\n"
                               "  if (u_lit != 0) {\n"
                               "    vec3 n = normalize(v_nrm);\n"
                               "    float diff = abs(dot(n, u_light));\n"
                               "    if ((u_fx & FX_SUN) != 0 && u_map == 0) {\n"
                               "      float depth = v_rel.z + u_cam_z;\n"
                               "      vec3 sun = sunlight(depth);\n"
                               "      float caus = (u_fx & FX_CAUSTICS) != 0 && depth > 0.0 && depth < 40.0 ?\n"
                               "          caustic(v_rel.xy + u_cam_mod.xy, depth) * max(-n.z, 0.0) : 0.0;\n"
                               "      c.rgb *= 0.30 * sun + 0.85 * sun * diff * (1.0 + 1.2 * caus);\n"
                               "    } else c.rgb *= 0.35 + 0.7 * diff;\n"
                               "  }\n"
                               "  o_col = vec4(fogged(c.rgb, v_rel), c.a);\n"
                               "}\n";

void ren_locate(ren_prog *p)
{
    p->u_vp = glGetUniformLocation(p->id, "u_vp");
    p->u_model = glGetUniformLocation(p->id, "u_model");
    p->u_offset = glGetUniformLocation(p->id, "u_offset");
    p->u_cam_z = glGetUniformLocation(p->id, "u_cam_z");
    p->u_vis = glGetUniformLocation(p->id, "u_vis");
    p->u_fog = glGetUniformLocation(p->id, "u_fog");
    p->u_mode = glGetUniformLocation(p->id, "u_mode");
    p->u_rmin = glGetUniformLocation(p->id, "u_rmin");
    p->u_rmax = glGetUniformLocation(p->id, "u_rmax");
    p->u_ramp = glGetUniformLocation(p->id, "u_ramp");
    p->u_light = glGetUniformLocation(p->id, "u_light");
    p->u_lit = glGetUniformLocation(p->id, "u_lit");
    p->u_tint = glGetUniformLocation(p->id, "u_tint");
    p->u_fx = glGetUniformLocation(p->id, "u_fx");
    p->u_map = glGetUniformLocation(p->id, "u_map");
    p->u_cam_mod = glGetUniformLocation(p->id, "u_cam_mod");
    p->u_contour = glGetUniformLocation(p->id, "u_contour");
    p->u_time = glGetUniformLocation(p->id, "u_time");
    p->u_kview = glGetUniformLocation(p->id, "u_kview");
    p->u_ksun = glGetUniformLocation(p->id, "u_ksun");
    p->u_amb = glGetUniformLocation(p->id, "u_amb");
    p->u_sky = glGetUniformLocation(p->id, "u_sky");
    p->u_box = glGetUniformLocation(p->id, "u_box");
    p->u_snow_off = glGetUniformLocation(p->id, "u_snow_off");
    p->u_px = glGetUniformLocation(p->id, "u_px");
}

/* ------------------------------------------------------------ colours */

static const float ramp_stops[8][3] = {
    {0.93f, 0.86f, 0.55f}, {0.62f, 0.82f, 0.42f}, {0.30f, 0.74f, 0.60f}, {0.18f, 0.58f, 0.80f},
    {0.20f, 0.38f, 0.78f}, {0.36f, 0.26f, 0.68f}, {0.48f, 0.16f, 0.50f}, {0.32f, 0.06f, 0.26f},
};

void ren_ramp_colour(float t, float rgb[3])
{
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    t *= 7.0f;
    int i = (int)t;
    if (i > 6)
        i = 6;
    float f = t - (float)i;
    for (int k = 0; k < 3; k++)
        rgb[k] = ramp_stops[i][k] + f * (ramp_stops[i + 1][k] - ramp_stops[i][k]);
}

ren_scene ren_scene_default(void)
{
    ren_scene s;
    memset(&s, 0, sizeof s);
    s.sky = ren_rgb(0.55f, 0.72f, 0.90f);
    s.water = ren_rgb(0.05f, 0.20f, 0.30f);
    s.visibility_m = 400;
    s.terrain = true;
    s.terrain_colour = true;
    s.terrain_grid = false;
    s.ramp_min = 0;
    s.ramp_max = 3200;
    s.water_surface = true;
    s.vehicle = true;
    s.trail = true;
    s.effects = REN_FX_ALL;
    for (int i = 0; i < 4; i++)
        s.H[i * 5] = 1;
    ren_orbit o = ren_orbit_default();
    ren_camera_for_view(REN_VIEW_ORBIT, &o, s.H, NULL, 0, 50, &s.cam);
    return s;
}

/* ------------------------------------------------------------ cameras */

static const char *view_names[REN_VIEW_COUNT] = {"orbit", "detached", "cockpit", "satellite"};

const char *ren_view_name(ren_view v)
{
    return v >= 0 && v < REN_VIEW_COUNT ? view_names[v] : "?";
}

ren_view ren_view_find(const char *name)
{
    for (int i = 0; i < REN_VIEW_COUNT; i++)
        if (strcmp(name, view_names[i]) == 0)
            return (ren_view)i;
    if (strcmp(name, "auv") == 0 || strcmp(name, "centre") == 0)
        return REN_VIEW_ORBIT;
    return REN_VIEW_COUNT;
}

ren_orbit ren_orbit_default(void)
{
    ren_orbit o = {15.0 * DYN_DEG, 30.0 * DYN_DEG, 0.0, 12.0};
    return o;
}

static void norm3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0) {
        v[0] /= n;
        v[1] /= n;
        v[2] /= n;
    }
}

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

void ren_camera_for_view(ren_view view, const ren_orbit *orbit, const double H[16],
                         const ren_pos *detached_eye, double nose_x, double satellite_alt,
                         ren_camera *c)
{
    const double px = H[12], py = H[13], pz = H[14];
    const double world_up[3] = {0, 0, -1};
    c->vfov = 55.0 * DYN_DEG;
    c->near_m = 0.2;
    c->far_m = 60000;
    c->ortho_half_h = 0;
    double twist = 0;
    switch (view) {
    case REN_VIEW_COCKPIT:
        c->eye = (ren_pos){px + H[0] * nose_x, py + H[1] * nose_x, pz + H[2] * nose_x};
        c->fwd[0] = H[0], c->fwd[1] = H[1], c->fwd[2] = H[2];
        c->up[0] = -H[8], c->up[1] = -H[9], c->up[2] = -H[10];
        c->near_m = 0.05;
        return;
    case REN_VIEW_SATELLITE: {
        /* An orthographic map, north up, centred on the vehicle. The eye
         * stands above the surface (and above any land) far enough that the
         * perspective frustum the terrain thread culls with (its vfov from
         * this eye) still covers the map at the surface. */
        const double half = satellite_alt > 1 ? satellite_alt : 1;
        const double above = 2.0 * half + 1000.0;
        c->eye = (ren_pos){px, py, -above};
        c->fwd[0] = 0, c->fwd[1] = 0, c->fwd[2] = 1;
        c->up[0] = 1, c->up[1] = 0, c->up[2] = 0;
        c->near_m = 1.0;
        c->far_m = above + 12000.0;
        c->ortho_half_h = half;
        return;
    }
    case REN_VIEW_DETACHED:
    case REN_VIEW_ORBIT:
    default: {
        if (view == REN_VIEW_DETACHED && detached_eye) {
            c->eye = *detached_eye; /* no eye yet: stand where the orbit would */
            break;
        }
        const double az = atan2(H[1], H[0]) + DYN_PI + orbit->lon;
        const double cl = cos(orbit->lat), d = orbit->dist > 0.5 ? orbit->dist : 0.5;
        c->eye = (ren_pos){px + d * cl * cos(az), py + d * cl * sin(az), pz - d * sin(orbit->lat)};
        twist = orbit->twist;
        break;
    }
    }
    double f[3] = {px - c->eye.x, py - c->eye.y, pz - c->eye.z};
    norm3(f);
    if (!(fabs(f[0]) + fabs(f[1]) + fabs(f[2]) > 0))
        f[0] = 1;
    double right[3], up[3];
    cross3(f, world_up, right);
    if (right[0] * right[0] + right[1] * right[1] + right[2] * right[2] < 1e-12) {
        const double north[3] = {1, 0, 0};
        cross3(f, north, right);
    }
    norm3(right);
    cross3(right, f, up);
    for (int k = 0; k < 3; k++) {
        c->fwd[k] = f[k];
        c->up[k] = up[k] * cos(twist) + right[k] * sin(twist);
    }
}

void ren_camera_heading_pitch(const ren_camera *c, double *heading, double *pitch)
{
    double h = atan2(c->fwd[1], c->fwd[0]);
    if (h < 0)
        h += 2 * DYN_PI;
    *heading = h;
    double horiz = sqrt(c->fwd[0] * c->fwd[0] + c->fwd[1] * c->fwd[1]);
    *pitch = atan2(-c->fwd[2], horiz);
}

/* The view-projection with the camera at the origin (camera-relative). */
void ren_camera_vp(const ren_ctx *r, const ren_camera *c, float out[16])
{
    vec3 eye = {0, 0, 0};
    vec3 ctr = {(float)c->fwd[0], (float)c->fwd[1], (float)c->fwd[2]};
    vec3 up = {(float)c->up[0], (float)c->up[1], (float)c->up[2]};
    mat4 view, proj, vp;
    glm_lookat(eye, ctr, up, view);
    const float aspect = (float)r->width / (float)r->height;
    if (c->ortho_half_h > 0) {
        const float hh = (float)c->ortho_half_h, hw = hh * aspect;
        glm_ortho(-hw, hw, -hh, hh, (float)c->near_m, (float)c->far_m, proj);
    } else {
        glm_perspective((float)c->vfov, aspect, (float)c->near_m, (float)c->far_m, proj);
    }
    glm_mat4_mul(proj, view, vp);
    memcpy(out, &vp[0][0], 16 * sizeof(float));
}

/* ------------------------------------------------------------ double mat4 */

typedef struct dmat4 {
    double m[16]; /* column-major */
} dmat4;

static dmat4 dm_identity(void)
{
    dmat4 a;
    memset(&a, 0, sizeof a);
    a.m[0] = a.m[5] = a.m[10] = a.m[15] = 1;
    return a;
}

static dmat4 dm_mul(const dmat4 *a, const dmat4 *b)
{
    dmat4 o;
    for (int c = 0; c < 4; c++)
        for (int rr = 0; rr < 4; rr++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a->m[k * 4 + rr] * b->m[c * 4 + k];
            o.m[c * 4 + rr] = s;
        }
    return o;
}

static dmat4 dm_translate(double x, double y, double z)
{
    dmat4 a = dm_identity();
    a.m[12] = x;
    a.m[13] = y;
    a.m[14] = z;
    return a;
}

/* Rotation by angle about a unit axis (right-handed). */
static dmat4 dm_rotate(double ang, double ax, double ay, double az)
{
    const double c = cos(ang), s = sin(ang), t = 1 - c;
    dmat4 a = dm_identity();
    a.m[0] = t * ax * ax + c;
    a.m[1] = t * ax * ay + s * az;
    a.m[2] = t * ax * az - s * ay;
    a.m[4] = t * ax * ay - s * az;
    a.m[5] = t * ay * ay + c;
    a.m[6] = t * ay * az + s * ax;
    a.m[8] = t * ax * az + s * ay;
    a.m[9] = t * ay * az - s * ax;
    a.m[10] = t * az * az + c;
    return a;
}

static void dm_to_float(const dmat4 *a, float out[16])
{
    for (int i = 0; i < 16; i++)
        out[i] = (float)a->m[i];
}

/* ------------------------------------------------------------ builders */

typedef struct vbuild {
    ren_overt *v;
    size_t n, cap;
} vbuild;

static void vb_push(vbuild *b, double x, double y, double z, const double n[3], const float col[4])
{
    if (b->n == b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 1024;
        ren_overt *nv = realloc(b->v, cap * sizeof *nv);
        if (!nv)
            return;
        b->v = nv;
        b->cap = cap;
    }
    b->v[b->n++] = (ren_overt){(float)x, (float)y, (float)z, (float)n[0], (float)n[1],
                               (float)n[2], col[0], col[1], col[2], col[3]};
}

/* A quad a b c d (counter-clockwise either way; culling is off). */
static void vb_quad(vbuild *b, const double a[3], const double bb[3], const double c[3],
                    const double d[3], const double n[3], const float col[4])
{
    vb_push(b, a[0], a[1], a[2], n, col);
    vb_push(b, bb[0], bb[1], bb[2], n, col);
    vb_push(b, c[0], c[1], c[2], n, col);
    vb_push(b, a[0], a[1], a[2], n, col);
    vb_push(b, c[0], c[1], c[2], n, col);
    vb_push(b, d[0], d[1], d[2], n, col);
}

/* An axis-aligned box. */
static void vb_box(vbuild *b, double x0, double y0, double z0, double x1, double y1, double z1,
                   const float col[4])
{
    const double p[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                            {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
    static const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
    static const double n[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
    for (int i = 0; i < 6; i++)
        vb_quad(b, p[f[i][0]], p[f[i][1]], p[f[i][2]], p[f[i][3]], n[i], col);
}

#define HULL_RINGS (DYN_MAX_STATIONS + 16)
#define HULL_FINE_RINGS (HULL_RINGS * 4)

/* The hull's levels of detail: segments round, profile points added
 * between two rings (Catmull-Rom on the radii, so the hull is smooth
 * through the stations), and the on-screen length (pixels) above which a
 * level is used. */
static const struct {
    int seg, sub;
    double min_px;
} hull_lods[3] = {{32, 3, 160.0}, {14, 1, 36.0}, {6, 0, 0.0}};

static double catmull(double p0, double p1, double p2, double p3, double t)
{
    const double t2 = t * t, t3 = t2 * t;
    return 0.5 * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                  (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

/* A quad with a normal per corner. */
static void vb_quad_n(vbuild *b, double p[4][3], double n[4][3], const float col[4])
{
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++)
        vb_push(b, p[order[i]][0], p[order[i]][1], p[order[i]][2], n[order[i]], col);
}

/* The hull of revolution through the profile rings (x, half-breadth,
 * half-height), elliptic sections, smooth normals (central differences
 * along the profile, the ellipse's own round it). */
static void hull_build(vbuild *b, const double *px, const double *py, const double *pz, int np,
                       int seg, int sub)
{
    double rx[HULL_FINE_RINGS], ry[HULL_FINE_RINGS], rz[HULL_FINE_RINGS];
    int nr = 0;
    for (int i = 0; i + 1 < np && nr < HULL_FINE_RINGS - 1; i++) {
        const int i0 = i > 0 ? i - 1 : 0, i3 = i + 2 < np ? i + 2 : np - 1;
        for (int q = 0; q <= sub && nr < HULL_FINE_RINGS - 1; q++) {
            const double t = (double)q / (sub + 1);
            rx[nr] = px[i] + t * (px[i + 1] - px[i]);
            ry[nr] = fmax(0.0, catmull(py[i0], py[i], py[i + 1], py[i3], t));
            rz[nr] = fmax(0.0, catmull(pz[i0], pz[i], pz[i + 1], pz[i3], t));
            nr++;
        }
    }
    rx[nr] = px[np - 1], ry[nr] = py[np - 1], rz[nr] = pz[np - 1];
    nr++;
    const float hull_col[4] = {0.95f, 0.72f, 0.12f, 1};
    const float band_col[4] = {0.15f, 0.15f, 0.18f, 1};
    for (int i = 0; i + 1 < nr; i++) {
        for (int k = 0; k < seg; k++) {
            double p[4][3], n[4][3];
            for (int c = 0; c < 4; c++) {
                const int ri = i + (c == 1 || c == 2);
                const double a = 2 * DYN_PI * (k + (c >= 2)) / seg;
                const double ca = cos(a), sa = sin(a);
                p[c][0] = rx[ri], p[c][1] = ry[ri] * ca, p[c][2] = rz[ri] * sa;
                const int lo = ri > 0 ? ri - 1 : 0, hi = ri + 1 < nr ? ri + 1 : nr - 1;
                const double di[3] = {rx[hi] - rx[lo], (ry[hi] - ry[lo]) * ca, (rz[hi] - rz[lo]) * sa};
                const double da[3] = {0, -ry[ri] * sa, rz[ri] * ca};
                double nn[3];
                cross3(di, da, nn);
                if (nn[1] * ca + nn[2] * sa < 0)
                    nn[0] = -nn[0], nn[1] = -nn[1], nn[2] = -nn[2];
                if (nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2] < 1e-14) {
                    nn[0] = ri == 0 ? -1 : 1; /* a tip: along the axis */
                    nn[1] = nn[2] = 0;
                }
                norm3(nn);
                memcpy(n[c], nn, sizeof nn);
            }
            /* A dark band over the top marks which way is up. */
            const double am = 2 * DYN_PI * (k + 0.5) / seg;
            const float *col = (am > 1.3 * DYN_PI && am < 1.7 * DYN_PI) ? band_col : hull_col;
            vb_quad_n(b, p, n, col);
        }
    }
}

int ren_vehicle_set(ren_ctx *r, const dyn_vehicle *veh)
{
    if (r->backend == REN_BACKEND_NULL) {
        r->have_vehicle = true;
        return 0;
    }
    /* The profile: tail point, tail cone, the stations, a rounded nose. */
    double rx[HULL_RINGS], ry[HULL_RINGS], rz[HULL_RINGS];
    int nr = 0;
    const int ns = veh->station_count;
    if (ns < 1)
        return -1;
    const double x0 = veh->station_x[0], x1 = veh->station_x[ns - 1];
    const double by0 = veh->station_b[0] / 2, bz0 = veh->station_h[0] / 2;
    const double by1 = veh->station_b[ns - 1] / 2, bz1 = veh->station_h[ns - 1] / 2;
    const double tail_len = 2.2 * (by0 > bz0 ? by0 : bz0), nose_len = 1.1 * (by1 > bz1 ? by1 : bz1);
    const int tail_rings = 5, nose_rings = 7;
    for (int i = 0; i < tail_rings; i++) {
        double t = (double)i / tail_rings; /* 0 at the tip */
        double s = 0.08 + 0.92 * sin(t * DYN_PI / 2);
        rx[nr] = x0 - tail_len * (1 - t);
        ry[nr] = by0 * s;
        rz[nr] = bz0 * s;
        nr++;
    }
    for (int i = 0; i < ns; i++) {
        rx[nr] = veh->station_x[i];
        ry[nr] = veh->station_b[i] / 2 > 0.01 ? veh->station_b[i] / 2 : 0.01;
        rz[nr] = veh->station_h[i] / 2 > 0.01 ? veh->station_h[i] / 2 : 0.01;
        nr++;
    }
    for (int i = 1; i <= nose_rings; i++) {
        double a = (double)i / nose_rings * DYN_PI / 2;
        double s = i == nose_rings ? 0.0 : cos(a);
        rx[nr] = x1 + nose_len * sin(a);
        ry[nr] = by1 * s;
        rz[nr] = bz1 * s;
        nr++;
    }
    r->veh_length = rx[nr - 1] - rx[0];
    vbuild b = {0};
    for (int l = 0; l < 3; l++) {
        b.n = 0;
        hull_build(&b, rx, ry, rz, nr, hull_lods[l].seg, hull_lods[l].sub);
        if (b.n == 0) {
            free(b.v);
            return -1;
        }
        ren_omesh_make(&r->hull_lod[l], b.v, b.n);
    }
    b.n = 0;
    /* The unit fin: chord along x, hinge at x = 0 (a quarter chord back
     * from the leading edge), span along y from 0 to 1, thin in z. */
    const float fin_col[4] = {0.20f, 0.22f, 0.26f, 1};
    vb_box(&b, -0.75, 0, -0.04, 0.25, 1, 0.04, fin_col);
    ren_omesh_make(&r->fin, b.v, b.n);
    b.n = 0;
    /* The unit blade: radial along y 0..1, in the x-z plane thin. */
    const float blade_col[4] = {0.75f, 0.60f, 0.30f, 1};
    vb_box(&b, -0.05, 0.15, -0.18, 0.05, 1, 0.18, blade_col);
    vb_box(&b, -0.35, -0.15, -0.15, 0.2, 0.15, 0.15, blade_col); /* hub */
    ren_omesh_make(&r->blade, b.v, b.n);
    free(b.v);
    /* Fin hinge positions (body): 0-1 bow planes port, stbd; 2-3 stern
     * planes port, stbd; 4-5 bow rudders up, down; 6-7 stern rudders. */
    const double len = x1 - x0;
    const double xb = x1 - 0.19 * len, xs = x0 + 0.08 * len;
    const double rad = (by1 > bz1 ? by1 : bz1);
    r->fin_span = 0.55 * rad + 0.05;
    r->fin_chord = 0.10 * len;
    const double hinge[8][3] = {{xb, -by1, 0}, {xb, by1, 0}, {xs, -by0, 0}, {xs, by0, 0},
                                {xb, 0, -bz1}, {xb, 0, bz1}, {xs, 0, -bz0}, {xs, 0, bz0}};
    memcpy(r->fin_pos, hinge, sizeof hinge);
    r->prop_pos[0][0] = r->prop_pos[1][0] = x0 - tail_len * 0.55;
    r->prop_pos[0][1] = -by0 * 0.85;
    r->prop_pos[1][1] = by0 * 0.85;
    r->prop_pos[0][2] = r->prop_pos[1][2] = 0;
    r->have_vehicle = true;
    return 0;
}

static void build_pool(ren_ctx *r)
{
    vbuild b = {0};
    const double L = REN_POOL_LENGTH_M / 2, W = REN_POOL_WIDTH_M / 2, D = REN_POOL_DEPTH_M;
    const double deck = -0.30, deck_out = 150.0;
    const float floor_col[4] = {0.62f, 0.84f, 0.88f, 1}, wall_col[4] = {0.80f, 0.90f, 0.94f, 1};
    const float lane_col[4] = {0.05f, 0.12f, 0.40f, 1}, deck_col[4] = {0.72f, 0.70f, 0.66f, 1};
    const double up[3] = {0, 0, -1};
    {
        const double a[3] = {-L, -W, D}, bb[3] = {L, -W, D}, c[3] = {L, W, D}, d[3] = {-L, W, D};
        vb_quad(&b, a, bb, c, d, up, floor_col);
    }
    /* Eight lanes along the length, a dark line down each lane's middle
     * with a T at each end, 2 m short of the walls. */
    const int lanes = 8;
    const double zl = D - 0.004, hw = 0.127, lx = L - 2.0;
    for (int i = 0; i < lanes; i++) {
        double yc = -W + REN_POOL_WIDTH_M * (i + 0.5) / lanes;
        const double a[3] = {-lx, yc - hw, zl}, bb[3] = {lx, yc - hw, zl}, c[3] = {lx, yc + hw, zl},
                     d[3] = {-lx, yc + hw, zl};
        vb_quad(&b, a, bb, c, d, up, lane_col);
        for (int e = -1; e <= 1; e += 2) {
            double x = e * lx;
            const double ta[3] = {x - hw, yc - 0.5, zl}, tb[3] = {x + hw, yc - 0.5, zl},
                         tc[3] = {x + hw, yc + 0.5, zl}, td[3] = {x - hw, yc + 0.5, zl};
            vb_quad(&b, ta, tb, tc, td, up, lane_col);
        }
    }
    /* Walls (inward normals) from the floor up to the deck. */
    const double wn[4][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    const double wp[4][4][3] = {
        {{-L, -W, D}, {-L, W, D}, {-L, W, deck}, {-L, -W, deck}},
        {{L, -W, D}, {L, W, D}, {L, W, deck}, {L, -W, deck}},
        {{-L, -W, D}, {L, -W, D}, {L, -W, deck}, {-L, -W, deck}},
        {{-L, W, D}, {L, W, D}, {L, W, deck}, {-L, W, deck}},
    };
    for (int i = 0; i < 4; i++)
        vb_quad(&b, wp[i][0], wp[i][1], wp[i][2], wp[i][3], wn[i], wall_col);
    /* Lane targets on the end walls, and the deck around the pool. */
    for (int i = 0; i < lanes; i++) {
        double yc = -W + REN_POOL_WIDTH_M * (i + 0.5) / lanes;
        for (int e = -1; e <= 1; e += 2) {
            double x = e * (L - 0.004);
            const double ta[3] = {x, yc - hw, D}, tb[3] = {x, yc + hw, D}, tc[3] = {x, yc + hw, 0.3},
                         td[3] = {x, yc - hw, 0.3};
            vb_quad(&b, ta, tb, tc, td, wn[e < 0 ? 0 : 1], lane_col);
        }
    }
    const double o = deck_out;
    const double dq[4][4][3] = {
        {{-L - o, -W - o, deck}, {L + o, -W - o, deck}, {L + o, -W, deck}, {-L - o, -W, deck}},
        {{-L - o, W, deck}, {L + o, W, deck}, {L + o, W + o, deck}, {-L - o, W + o, deck}},
        {{-L - o, -W, deck}, {-L, -W, deck}, {-L, W, deck}, {-L - o, W, deck}},
        {{L, -W, deck}, {L + o, -W, deck}, {L + o, W, deck}, {L, W, deck}},
    };
    for (int i = 0; i < 4; i++)
        vb_quad(&b, dq[i][0], dq[i][1], dq[i][2], dq[i][3], up, deck_col);
    ren_omesh_make(&r->pool_tris, b.v, b.n);
    free(b.v);
}

/* ------------------------------------------------------------ init */

int ren_scene_init(ren_ctx *r, ren_error *err)
{
    const char *const vs_t[] = {vs_terrain, NULL};
    r->terrain.id = ren_program_build_v(vs_t, fs_terrain, err);
    if (!r->terrain.id)
        return -1;
    ren_locate(&r->terrain);
    r->object.id = ren_program_build(vs_object, fs_object, err);
    if (!r->object.id)
        return -1;
    ren_locate(&r->object);
    /* Terrain buffers at the initial capacity. */
    glGenVertexArrays(1, &r->ter_vao);
    glGenBuffers(1, &r->ter_vbo);
    glGenBuffers(1, &r->ter_ibo);
    r->ter_vcap = 0;
    r->ter_tcap = 0;
    /* Trail and water: dynamic buffers sized once. */
    glGenVertexArrays(1, &r->trail_vao);
    glGenBuffers(1, &r->trail_vbo);
    glBindVertexArray(r->trail_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->trail_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)((size_t)r->def.trail_points * sizeof(ren_overt)),
                 NULL, GL_DYNAMIC_DRAW);
    for (int a = 0; a < 3; a++)
        glEnableVertexAttribArray((GLuint)a);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)0);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(3 * sizeof(float)));
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(6 * sizeof(float)));
    glGenVertexArrays(1, &r->water_vao);
    glGenBuffers(1, &r->water_vbo);
    glBindVertexArray(r->water_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->water_vbo);
    glBufferData(GL_ARRAY_BUFFER, 6 * sizeof(ren_overt), NULL, GL_DYNAMIC_DRAW);
    for (int a = 0; a < 3; a++)
        glEnableVertexAttribArray((GLuint)a);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)0);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(3 * sizeof(float)));
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(ren_overt), (void *)(6 * sizeof(float)));
    glBindVertexArray(0);
    build_pool(r);
    if (ren_fx_init(r, err) != 0)
        return -1;
    if (r->def.terrain_verts && r->def.terrain_tris) {
        /* Size the terrain buffers up front. */
        ter_mesh m;
        memset(&m, 0, sizeof m);
        ren_terrain_upload(r, &m, NULL, 0);
    }
    return 0;
}

void ren_scene_fini(ren_ctx *r)
{
    if (r->terrain.id)
        glDeleteProgram(r->terrain.id);
    if (r->object.id)
        glDeleteProgram(r->object.id);
    if (r->ter_vao) {
        glDeleteVertexArrays(1, &r->ter_vao);
        glDeleteBuffers(1, &r->ter_vbo);
        glDeleteBuffers(1, &r->ter_ibo);
    }
    if (r->trail_vao) {
        glDeleteVertexArrays(1, &r->trail_vao);
        glDeleteBuffers(1, &r->trail_vbo);
    }
    if (r->water_vao) {
        glDeleteVertexArrays(1, &r->water_vao);
        glDeleteBuffers(1, &r->water_vbo);
    }
    for (int l = 0; l < 3; l++)
        ren_omesh_free(&r->hull_lod[l]);
    ren_fx_fini(r);
    ren_omesh_free(&r->fin);
    ren_omesh_free(&r->blade);
    ren_omesh_free(&r->pool_tris);
    ren_omesh_free(&r->pool_lines);
    ren_omesh_free(&r->unit_quad);
}

/* ------------------------------------------------------------ terrain */

static int ter_grow(ren_ctx *r, size_t verts, size_t tris)
{
    if (verts <= r->ter_vcap && tris <= r->ter_tcap)
        return 0;
    size_t vcap = r->ter_vcap, tcap = r->ter_tcap;
    if (vcap < r->def.terrain_verts)
        vcap = r->def.terrain_verts;
    if (tcap < r->def.terrain_tris)
        tcap = r->def.terrain_tris;
    while (vcap < verts)
        vcap *= 2;
    while (tcap < tris)
        tcap *= 2;
    /* The stage holds packed vertices (6 floats), then a filtered index
     * (3 uint32 per triangle) when a mesh has non-finite vertices. */
    float *stage = malloc(vcap * 6 * sizeof(float) + tcap * 3 * sizeof(uint32_t));
    if (!stage)
        return -1;
    free(r->ter_stage);
    r->ter_stage = stage;
    r->ter_vcap = vcap;
    r->ter_tcap = tcap;
    r->stats.capacity_grows++;
    if (r->backend == REN_BACKEND_NULL)
        return 0;
    glBindVertexArray(r->ter_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->ter_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(vcap * 6 * sizeof(float)), NULL, GL_DYNAMIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ter_ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(tcap * 3 * sizeof(uint32_t)), NULL,
                 GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)0);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)(3 * sizeof(float)));
    glBindVertexArray(0);
    return 0;
}

int ren_terrain_upload(ren_ctx *r, const ter_mesh *m, const uint32_t *index, size_t tris)
{
    const size_t nv = m->vert_count;
    if (ter_grow(r, nv, tris) != 0)
        return -1;
    if (nv == 0 || tris == 0 || !index) {
        r->have_terrain = false;
        return 0;
    }
    float *st = r->ter_stage;
    size_t bad = 0;
    for (size_t i = 0; i < nv; i++) {
        const ter_vertex *v = &m->verts[i];
        float *o = st + i * 6;
        if (isfinite(v->x) && isfinite(v->y) && isfinite(v->z)) {
            o[0] = v->x, o[1] = v->y, o[2] = v->z;
            float nx = v->nx, ny = v->ny, nz = v->nz;
            if (!(isfinite(nx) && isfinite(ny) && isfinite(nz)))
                nx = 0, ny = 0, nz = -1;
            o[3] = nx, o[4] = ny, o[5] = nz;
        } else {
            o[0] = o[1] = o[2] = 0;
            o[3] = o[4] = 0, o[5] = -1;
            bad++;
        }
    }
    const uint32_t *idx = index;
    size_t ntri = tris;
    if (bad) {
        /* Drop every triangle that touches a non-finite vertex. */
        uint32_t *fi = (uint32_t *)(st + r->ter_vcap * 6);
        ntri = 0;
        for (size_t t = 0; t < tris; t++) {
            const uint32_t *tri = index + 3 * t;
            bool ok = true;
            for (int k = 0; k < 3; k++) {
                const ter_vertex *v = &m->verts[tri[k]];
                ok = ok && isfinite(v->x) && isfinite(v->y) && isfinite(v->z);
            }
            if (ok) {
                memcpy(fi + 3 * ntri, tri, 3 * sizeof *tri);
                ntri++;
            }
        }
        idx = fi;
    }
    r->stats.nonfinite_verts = bad;
    r->stats.terrain_verts = nv;
    r->stats.terrain_uploads++;
    r->ter_tris = ntri;
    r->ter_origin_x = m->origin_x;
    r->ter_origin_y = m->origin_y;
    r->have_terrain = true;
    if (r->backend == REN_BACKEND_NULL)
        return 0;
    glBindVertexArray(r->ter_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->ter_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(nv * 6 * sizeof(float)), st);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ter_ibo);
    glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, (GLsizeiptr)(ntri * 3 * sizeof(uint32_t)), idx);
    glBindVertexArray(0);
    return 0;
}

void ren_terrain_clear(ren_ctx *r) { r->have_terrain = false; }

/* ------------------------------------------------------------ trail */

void ren_trail_push(ren_ctx *r, ren_pos p)
{
    if (!(isfinite(p.x) && isfinite(p.y) && isfinite(p.z)))
        return;
    const int n = r->def.trail_points;
    if (r->trail_count > 0) {
        const ren_pos *last = &r->trail[(r->trail_head + r->trail_count - 1) % n];
        double dx = p.x - last->x, dy = p.y - last->y, dz = p.z - last->z;
        if (dx * dx + dy * dy + dz * dz < 0.04) /* 20 cm between points */
            return;
    }
    if (r->trail_count < n) {
        r->trail[(r->trail_head + r->trail_count) % n] = p;
        r->trail_count++;
    } else {
        r->trail[r->trail_head] = p;
        r->trail_head = (r->trail_head + 1) % n;
    }
}

void ren_trail_clear(ren_ctx *r)
{
    r->trail_head = 0;
    r->trail_count = 0;
}

/* ------------------------------------------------------------ drawing */

void ren_frame_begin(ren_ctx *r, const ren_scene *s)
{
    r->stats.draw_calls = 0;
    r->stats.triangles = 0;
    r->stats.terrain_tris = 0;
    if (r->backend == REN_BACKEND_NULL)
        return;
    glBindFramebuffer(GL_FRAMEBUFFER, r->backend == REN_BACKEND_HEADLESS ? r->fbo : 0);
    glViewport(0, 0, r->width, r->height);
    const ren_rgba c = s->cam.eye.z >= 0 ? ren_water_colour(s) : s->sky;
    glClearColor(c.r, c.g, c.b, 1);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

static void draw_omesh(ren_ctx *r, const ren_omesh *m, const dmat4 *model, ren_rgba tint,
                       bool lit, GLenum mode)
{
    float mf[16];
    dm_to_float(model, mf);
    glUniformMatrix4fv(r->object.u_model, 1, GL_FALSE, mf);
    glUniform4f(r->object.u_tint, tint.r, tint.g, tint.b, tint.a);
    glUniform1i(r->object.u_lit, lit ? 1 : 0);
    glBindVertexArray(m->vao);
    glDrawArrays(mode, 0, m->count);
    r->stats.draw_calls++;
    if (mode == GL_TRIANGLES)
        r->stats.triangles += (size_t)m->count / 3;
}

/* The vehicle's length on the screen, pixels (the level of detail's
 * measure: the VTRA idea applied to the vehicle). */
static double vehicle_px(const ren_ctx *r, const ren_scene *s)
{
    const ren_camera *c = &s->cam;
    if (c->ortho_half_h > 0)
        return r->veh_length * r->height / (2.0 * c->ortho_half_h);
    const double dx = s->H[12] - c->eye.x, dy = s->H[13] - c->eye.y, dz = s->H[14] - c->eye.z;
    const double along = dx * c->fwd[0] + dy * c->fwd[1] + dz * c->fwd[2];
    const double d = fmax(sqrt(dx * dx + dy * dy + dz * dz), fmax(along, c->near_m));
    return r->veh_length * r->height / (2.0 * tan(c->vfov / 2) * d);
}

static int vehicle_lod(const ren_ctx *r, const ren_scene *s)
{
    if (!(s->effects & (1u << REN_FX_LOD)))
        return 0;
    const double px = vehicle_px(r, s);
    for (int l = 0; l < 2; l++)
        if (px >= hull_lods[l].min_px)
            return l;
    return 2;
}

static void draw_vehicle(ren_ctx *r, const ren_scene *s)
{
    dmat4 H;
    memcpy(H.m, s->H, sizeof H.m);
    H.m[12] -= s->cam.eye.x;
    H.m[13] -= s->cam.eye.y;
    H.m[14] -= s->cam.eye.z;
    const ren_rgba white = {1, 1, 1, 1};
    const int lod = vehicle_lod(r, s);
    r->stats.vehicle_lod = lod;
    draw_omesh(r, &r->hull_lod[lod], &H, white, true, GL_TRIANGLES);
    /* Under a few pixels the fins and propellers are not drawn at all. */
    if (lod == 2 && vehicle_px(r, s) < 6.0)
        return;
    /* Fins: span direction, deflection axis, and the actuator state. */
    const double defl[8] = {s->act[DYN_ACT_BOW_PORT], s->act[DYN_ACT_BOW_STBD],
                            s->act[DYN_ACT_STERN], s->act[DYN_ACT_STERN],
                            0, 0, s->act[DYN_ACT_RUDDER], s->act[DYN_ACT_RUDDER]};
    for (int i = 0; i < 8; i++) {
        const bool plane = i < 4;
        const double sgn = (i % 2 == 0) ? -1 : 1; /* port / upper first */
        /* Basis: local x -> body x; local y (span) -> +-y or +-z;
         * local z (thickness) -> the remaining axis. */
        dmat4 basis = dm_identity();
        if (plane) {
            basis.m[5] = sgn; /* span along +-y */
            basis.m[10] = sgn;
        } else {
            basis.m[5] = 0, basis.m[6] = sgn; /* span along +-z */
            basis.m[9] = -sgn, basis.m[10] = 0;
        }
        dmat4 scale = dm_identity();
        scale.m[0] = r->fin_chord;
        scale.m[5] = r->fin_span;
        scale.m[10] = r->fin_chord;
        dmat4 rot = plane ? dm_rotate(defl[i], 0, 1, 0) : dm_rotate(defl[i], 0, 0, 1);
        dmat4 tr = dm_translate(r->fin_pos[i][0], r->fin_pos[i][1], r->fin_pos[i][2]);
        dmat4 m1 = dm_mul(&tr, &rot);
        dmat4 m2 = dm_mul(&m1, &basis);
        dmat4 m3 = dm_mul(&m2, &scale);
        dmat4 m = dm_mul(&H, &m3);
        draw_omesh(r, &r->fin, &m, white, true, GL_TRIANGLES);
    }
    /* Twin propellers, counter-rotating, three blades each. */
    const double prop_r = r->fin_span * 0.6;
    for (int p = 0; p < 2; p++) {
        const double dir = p == 0 ? 1 : -1;
        dmat4 tr = dm_translate(r->prop_pos[p][0], r->prop_pos[p][1], r->prop_pos[p][2]);
        for (int k = 0; k < 3; k++) {
            dmat4 rot = dm_rotate(dir * s->prop_angle + k * 2 * DYN_PI / 3, 1, 0, 0);
            dmat4 sc = dm_identity();
            sc.m[0] = prop_r;
            sc.m[5] = prop_r;
            sc.m[10] = prop_r;
            dmat4 m1 = dm_mul(&tr, &rot);
            dmat4 m2 = dm_mul(&m1, &sc);
            dmat4 m = dm_mul(&H, &m2);
            draw_omesh(r, &r->blade, &m, white, true, GL_TRIANGLES);
        }
    }
}

static void draw_others(ren_ctx *r, const ren_scene *s)
{
    for (int i = 0; i < s->other_count; i++) {
        const ren_other *o = &s->others[i];
        dmat4 H;
        memcpy(H.m, o->H, sizeof H.m);
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                H.m[k * 4 + j] *= o->scale;
        H.m[12] -= s->cam.eye.x;
        H.m[13] -= s->cam.eye.y;
        H.m[14] -= s->cam.eye.z;
        /* the middle level of detail: others are seldom close */
        draw_omesh(r, &r->hull_lod[1], &H, o->tint, true, GL_TRIANGLES);
    }
}

static void draw_trail(ren_ctx *r, const ren_scene *s)
{
    const int n = r->def.trail_points, cnt = r->trail_count;
    if (cnt < 2)
        return;
    for (int i = 0; i < cnt; i++) {
        const ren_pos *p = &r->trail[(r->trail_head + i) % n];
        float age = (float)i / (float)(cnt - 1);
        r->trail_stage[i] = (ren_overt){(float)(p->x - s->cam.eye.x), (float)(p->y - s->cam.eye.y),
                                        (float)(p->z - s->cam.eye.z), 0, 0, -1, 1.0f, 0.45f, 0.10f,
                                        0.25f + 0.75f * age};
    }
    glBindVertexArray(r->trail_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->trail_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)((size_t)cnt * sizeof(ren_overt)),
                    r->trail_stage);
    dmat4 id = dm_identity();
    float mf[16];
    dm_to_float(&id, mf);
    glUniformMatrix4fv(r->object.u_model, 1, GL_FALSE, mf);
    glUniform4f(r->object.u_tint, 1, 1, 1, 1);
    glUniform1i(r->object.u_lit, 0);
    glDrawArrays(GL_LINE_STRIP, 0, cnt);
    r->stats.draw_calls++;
}

void ren_draw_scene(ren_ctx *r, const ren_scene *s)
{
    if (r->backend == REN_BACKEND_NULL) {
        if (s->terrain && r->have_terrain)
            r->stats.terrain_tris = r->ter_tris;
        return;
    }
    float vp[16];
    ren_camera_vp(r, &s->cam, vp);
    r->stats.vehicle_lod = -1;
    r->stats.snow_points = 0;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    if (s->terrain && r->have_terrain && r->ter_tris > 0) {
        glUseProgram(r->terrain.id);
        ren_set_common(&r->terrain, s, vp);
        glUniform1f(r->terrain.u_contour, (float)ren_contour_interval(r, &s->cam));
        glUniform3f(r->terrain.u_offset, (float)(r->ter_origin_x - s->cam.eye.x),
                    (float)(r->ter_origin_y - s->cam.eye.y), (float)(0.0 - s->cam.eye.z));
        glUniform1f(r->terrain.u_rmin, s->ramp_min);
        glUniform1f(r->terrain.u_rmax, s->ramp_max);
        glUniform3fv(r->terrain.u_ramp, 8, &ramp_stops[0][0]);
        glUniform1i(r->terrain.u_mode, s->terrain_colour ? 0 : 1);
        glBindVertexArray(r->ter_vao);
        if (s->terrain_grid) {
            glEnable(GL_POLYGON_OFFSET_FILL);
            glPolygonOffset(1.0f, 1.0f);
        }
        glDrawElements(GL_TRIANGLES, (GLsizei)(r->ter_tris * 3), GL_UNSIGNED_INT, (void *)0);
        r->stats.draw_calls++;
        r->stats.triangles += r->ter_tris;
        r->stats.terrain_tris = r->ter_tris;
        if (s->terrain_grid) {
            glDisable(GL_POLYGON_OFFSET_FILL);
            glUniform1i(r->terrain.u_mode, 2);
            glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
            glDrawElements(GL_TRIANGLES, (GLsizei)(r->ter_tris * 3), GL_UNSIGNED_INT, (void *)0);
            glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
            r->stats.draw_calls++;
        }
    }
    glUseProgram(r->object.id);
    ren_set_common(&r->object, s, vp);
    if (s->pool && r->pool_tris.count) {
        dmat4 m = dm_translate(-s->cam.eye.x, -s->cam.eye.y, -s->cam.eye.z);
        draw_omesh(r, &r->pool_tris, &m, (ren_rgba){1, 1, 1, 1}, true, GL_TRIANGLES);
    }
    if (s->vehicle && r->have_vehicle)
        draw_vehicle(r, s);
    if (r->have_vehicle)
        draw_others(r, s);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    if (s->trail)
        draw_trail(r, s);
    /* The map shows the floor, not the surface over it. */
    if (s->water_surface && s->cam.ortho_half_h <= 0) {
        glDepthMask(GL_FALSE);
        ren_draw_water(r, s, vp);
        glDepthMask(GL_TRUE);
    }
    if ((s->effects & (1u << REN_FX_SNOW)) && s->cam.ortho_half_h <= 0 && s->cam.eye.z > 0) {
        glDepthMask(GL_FALSE);
        ren_draw_snow(r, s, vp);
        glDepthMask(GL_TRUE);
    }
    glDisable(GL_BLEND);
    glBindVertexArray(0);
}
