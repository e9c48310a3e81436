/* SPDX-License-Identifier: MIT
 * ren.h: auvsim's renderer, the contract. The only module that includes
 * <epoxy/gl.h>; everything that reaches the GPU goes through here: the
 * piloting window (ui/), the frame-rate benchmark (bench frames) and the
 * tests all draw with the same functions.
 *
 * Conventions, once for the whole header:
 *   - World frame as in dyn.h and ter.h: x north, y east, z depth (positive
 *     down), metres, double. The GPU gets float offsets from the camera
 *     (camera-relative rendering): positions are subtracted in double on the
 *     CPU, so a 300 km bay keeps millimetre precision near the eye.
 *   - Body frame: x forward, y starboard, z down; the vehicle's pose is the
 *     H-matrix of dyn_state_hmatrix (column-major, world = H body).
 *   - Angles in radians. Colours are ren_rgba (0..1 floats).
 *   - 2-D coordinates are pixels from the top-left corner of the target.
 *   - Threads: a ren_ctx belongs to the thread that created it (the thread
 *     whose GL context is current); every ren_ function is called on it.
 *     Nothing here starts a thread.
 *   - Memory: buffers are sized at creation (and grown only when the terrain
 *     settings ask for a bigger mesh); nothing is allocated per frame.
 *   - Errors: creation and file output return NULL / -1 with a ren_error
 *     "what: why"; draws on a NULL-backend context do nothing but count.
 *
 * Backends (ren_def.backend):
 *   REN_BACKEND_CURRENT   the caller made a GL 3.3 core context current
 *                         (ui/'s SDL platform file does this for a window);
 *                         ren draws to framebuffer 0.
 *   REN_BACKEND_HEADLESS  ren creates its own EGL context on Mesa's
 *                         surfaceless platform and draws into an FBO of
 *                         width x height (tests, benchmarks, --frames without
 *                         a display). Needs no X server.
 *   REN_BACKEND_NULL      no GL at all: every call is accepted and counted
 *                         (ren_stats), nothing is drawn; screenshots fail.
 *                         For tests of the UI logic on machines without GL.
 *
 * A frame:
 *   ren_frame_begin(r, &clear);
 *   ren_terrain_upload(r, mesh, index, tris);   // when a new mesh arrived
 *   ren_draw_scene(r, &scene);                  // terrain, pool, water, vehicle, trail
 *   ren_2d_begin(r); ren_2d_rect(...); ren_2d_text(...); ren_2d_end(r);
 *   ren_frame_end(r);                           // flush (ui swaps the window)
 */
#ifndef AUVSIM_REN_H
#define AUVSIM_REN_H

#include "dyn.h"
#include "ter.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ren_error {
    char msg[512];
} ren_error;

typedef struct ren_rgba {
    float r, g, b, a;
} ren_rgba;

static inline ren_rgba ren_rgb(float r, float g, float b)
{
    ren_rgba c = {r, g, b, 1.0f};
    return c;
}

/* ------------------------------------------------------------------------
 * Context
 * ---------------------------------------------------------------------- */

typedef enum ren_backend {
    REN_BACKEND_CURRENT,
    REN_BACKEND_HEADLESS,
    REN_BACKEND_NULL,
    REN_BACKEND_COUNT
} ren_backend;

#define REN_DEF_COOKIE 0x52454e44 /* "REND": set by ren_default_def */

typedef struct ren_def {
    int cookie;           /* from ren_default_def; ren_create refuses others */
    ren_backend backend;
    int width, height;    /* target size in pixels (HEADLESS: the FBO) */
    const char *font;     /* fontconfig pattern, default "DejaVu Sans:style=Book" */
    int font_px;          /* text height in pixels, default 14 */
    bool text;            /* load a font (false: ren_2d_text draws nothing; bench) */
    size_t terrain_verts; /* initial terrain capacity (grown on demand) */
    size_t terrain_tris;
    int trail_points;     /* trail ring size, default 4096 */
} ren_def;

ren_def ren_default_def(void);

typedef struct ren_ctx ren_ctx;

ren_ctx *ren_create(const ren_def *def, ren_error *err);
void ren_destroy(ren_ctx *r);
/* "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 core" or "null". */
const char *ren_info(const ren_ctx *r);
ren_backend ren_backend_of(const ren_ctx *r);
/* New target size (window resized; HEADLESS reallocates its FBO). */
void ren_resize(ren_ctx *r, int width, int height);
void ren_size(const ren_ctx *r, int *width, int *height);

/* Counters since ren_create (frames) or of the last frame (the rest). */
typedef struct ren_stats {
    uint64_t frames;
    size_t draw_calls;      /* last frame */
    size_t triangles;       /* last frame, 3-D and 2-D */
    size_t terrain_tris;    /* last frame */
    size_t terrain_verts;   /* in the last upload */
    size_t nonfinite_verts; /* in the last upload: replaced (collapsed), never drawn */
    size_t terrain_uploads;
    size_t capacity_grows;  /* times the terrain buffers were reallocated */
    int vehicle_lod;        /* last frame: 0 finest .. 2 coarsest, -1 not drawn */
    size_t snow_points;     /* last frame */
} ren_stats;
ren_stats ren_get_stats(const ren_ctx *r);

/* ------------------------------------------------------------------------
 * Cameras and views (thesis VII.B)
 * ---------------------------------------------------------------------- */

typedef struct ren_pos {
    double x, y, z; /* world, m */
} ren_pos;

typedef enum ren_view {
    REN_VIEW_ORBIT,     /* AUV-centre: the observer orbits and moves with the vehicle */
    REN_VIEW_DETACHED,  /* the observer stays where it was, looking at the vehicle */
    REN_VIEW_COCKPIT,   /* from the nose, along the body axes */
    REN_VIEW_SATELLITE, /* straight down from above, north up */
    REN_VIEW_COUNT
} ren_view;

const char *ren_view_name(ren_view v); /* "orbit", "detached", "cockpit", "satellite" */
ren_view ren_view_find(const char *name); /* REN_VIEW_COUNT if unknown */

/* The observer of the thesis's AUV-centre view, relative to the vehicle:
 * latitude above the vehicle's horizontal plane (+ looks down on it),
 * longitude round it from astern (0 = behind, + towards starboard... of the
 * heading), twist about the line of sight, distance in metres. */
typedef struct ren_orbit {
    double lat, lon, twist, dist;
} ren_orbit;
ren_orbit ren_orbit_default(void); /* 15 deg, 30 deg, 0, 12 m */

typedef struct ren_camera {
    ren_pos eye;         /* world */
    double fwd[3], up[3]; /* unit, world */
    double vfov;         /* full vertical angle, rad */
    double near_m, far_m;
    double ortho_half_h; /* > 0: orthographic, this many metres from the centre to the top
                            edge (the satellite map); 0: perspective */
} ren_camera;

/* The camera of a view. H is the vehicle's H-matrix; detached_eye is where
 * the detached observer stands (NULL: where the orbit would put it; ignored
 * by other views); nose_x the cockpit's body x (m ahead of the origin);
 * satellite_alt the satellite map's scale: metres from the map's centre (the
 * vehicle) to its top edge. The satellite camera is orthographic, north up,
 * from above the surface (a map: no perspective, so distances on it are
 * true and the scale bar holds everywhere). */
void ren_camera_for_view(ren_view view, const ren_orbit *orbit, const double H[16],
                         const ren_pos *detached_eye, double nose_x, double satellite_alt,
                         ren_camera *out);
/* Heading (from north, clockwise) and pitch (up +) of the camera's line of
 * sight, for the terrain thread's observer and culling. */
void ren_camera_heading_pitch(const ren_camera *c, double *heading, double *pitch);

/* ------------------------------------------------------------------------
 * The 3-D scene
 * ---------------------------------------------------------------------- */

/* Elevation colour ramp, shallow..deep mapped 0..1 by
 * t = sqrt((depth - ramp_min) / (ramp_max - ramp_min)) (the square root
 * spreads the shelf's colours); the shader and the legend use the same
 * eight stops. Land (depth < 0) is drawn green to brown. */
void ren_ramp_colour(float t, float rgb[3]);

/* Effects (issue 14), each switchable (the Terrain panel, `auvsim pilot
 * --effects`, bench frames's effects series). All off is the plain scene
 * bench frames measures: elevation colour and one fixed light. */
typedef enum ren_fx {
    REN_FX_SUN,      /* "sun": sunlight from above the surface, dimmed per colour channel
                        with depth (red first), on per-vertex normals; a fixed
                        hillshade on the map */
    REN_FX_SLOPE,    /* "slope": steep faces darkened and tinted as bare rock */
    REN_FX_CONTOURS, /* "contours": depth contours (the map's interval follows its scale) */
    REN_FX_DETAIL,   /* "detail": a sediment pattern anchored to the world (motion cue) */
    REN_FX_SNOW,     /* "snow": marine snow, particles anchored to the water round the eye */
    REN_FX_ABSORB,   /* "absorption": along the line of sight per channel, red first
                        (off: one grey fog) */
    REN_FX_CAUSTICS, /* "caustics": moving sunlight patterns near the surface */
    REN_FX_SURFACE,  /* "surface": the sea surface shaded (from below: Snell's window
                        and ripples; from above: reflection of the sky) */
    REN_FX_LOD,      /* "lod": the vehicle's level of detail by its size on screen
                        (off: always the finest) */
    REN_FX_COUNT
} ren_fx;
#define REN_FX_ALL ((1u << REN_FX_COUNT) - 1u)

const char *ren_fx_name(ren_fx f); /* "sun", "slope", ... */
ren_fx ren_fx_find(const char *name); /* REN_FX_COUNT if unknown */
/* Parse "all", "none" or names joined by commas, each optionally prefixed
 * by '-' to take it away from what came before ("all,-snow"). 0, or -1
 * with err "unknown effect 'x' (sun, slope, ...)". */
int ren_fx_parse(const char *list, unsigned *out, char *err, size_t err_size);
/* "sun,slope,..." of a mask ("none" when empty) into buf. */
void ren_fx_format(unsigned fx, char *buf, size_t size);

/* The NPS pool: 120 x 60 x 8 ft, long axis north, origin at its centre at
 * the surface. */
#define REN_POOL_LENGTH_M 36.576
#define REN_POOL_WIDTH_M 18.288
#define REN_POOL_DEPTH_M 2.4384

typedef struct ren_scene {
    ren_camera cam;
    ren_rgba sky;          /* clear colour above the water */
    ren_rgba water;        /* fog colour under the water */
    double visibility_m;   /* underwater: distance at which light falls to 1/e^2 */
    bool terrain;          /* draw the uploaded terrain mesh */
    bool terrain_colour;   /* elevation colours (false: one sand colour, lit) */
    bool terrain_grid;     /* wireframe over the terrain */
    float ramp_min, ramp_max; /* depth range of the colour ramp, m */
    bool pool;             /* draw the NPS pool */
    bool water_surface;    /* the sea surface at z = 0, from above and below */
    bool vehicle;
    double H[16];          /* vehicle pose (dyn_state_hmatrix) */
    double act[DYN_ACT_COUNT]; /* actuator states: fins (rad), rpm */
    double prop_angle;     /* propeller blade angle, rad (advance it with the rpm) */
    bool trail;
    unsigned effects;      /* REN_FX_* bits */
    double time_s;         /* animates caustics and ripples (sim time: deterministic) */
    /* Other vehicles (DIS entities): drawn as the vehicle's hull, tinted and
     * scaled; the array is read during ren_draw_scene only. */
    const struct ren_other *others;
    int other_count;
} ren_scene;

typedef struct ren_other {
    double H[16];  /* pose, world = H body, column-major (as ren_scene.H) */
    ren_rgba tint;
    double scale;  /* 1: the vehicle's own size */
} ren_other;

/* A scene with the defaults: everything on (effects REN_FX_ALL), sky and
 * water colours, visibility 400 m, ramp 0..3200 m, the identity pose. */
ren_scene ren_scene_default(void);

/* Clear the target: sky above water, fog colour below. */
void ren_frame_begin(ren_ctx *r, const ren_scene *s);
/* Draw the 3-D scene (call once between begin and end). */
void ren_draw_scene(ren_ctx *r, const ren_scene *s);
/* Finish the frame (glFlush on windows; HEADLESS waits for the frame). */
void ren_frame_end(ren_ctx *r);

/* Upload a terrain mesh: its vertices (x, y, z, normal) and `tris` triangles
 * of `index` (the whole mesh or a culled index list). Vertices are relative
 * to mesh->origin_x/y; non-finite ones are collapsed and counted. Buffers
 * are reused with glBufferSubData and grown only when the mesh is bigger
 * than any before. Returns 0, or -1 when out of memory. */
int ren_terrain_upload(ren_ctx *r, const ter_mesh *mesh, const uint32_t *index, size_t tris);
/* Forget the terrain (nothing drawn until the next upload). */
void ren_terrain_clear(ren_ctx *r);

/* Build the vehicle's drawing from its parameters: a hull of revolution
 * through the stations (elliptic sections of breadth b and height h, a
 * rounded nose and a tail cone), eight fins (bow and stern planes, upper
 * and lower bow and stern rudders) and twin propellers. Call once, and
 * again after an edit of the stations. */
int ren_vehicle_set(ren_ctx *r, const dyn_vehicle *v);

/* The trail: a ring of world positions drawn as a line. */
void ren_trail_push(ren_ctx *r, ren_pos p);
void ren_trail_clear(ren_ctx *r);

/* ------------------------------------------------------------------------
 * 2-D batch (the panels)
 * ---------------------------------------------------------------------- */

void ren_2d_begin(ren_ctx *r);
void ren_2d_rect(ren_ctx *r, float x, float y, float w, float h, ren_rgba c);
void ren_2d_frame(ren_ctx *r, float x, float y, float w, float h, float width, ren_rgba c);
void ren_2d_line(ren_ctx *r, float x0, float y0, float x1, float y1, float width, ren_rgba c);
/* A strip chart: n samples of a ring whose oldest is at `head`, scaled so
 * that lo..hi fills the height; NaN samples leave gaps. */
void ren_2d_strip(ren_ctx *r, float x, float y, float w, float h, const float *samples, int n,
                  int head, float lo, float hi, ren_rgba c);
/* Horizontal colour ramp of the terrain colours (the legend). */
void ren_2d_ramp(ren_ctx *r, float x, float y, float w, float h);
/* Text with its top-left corner at (x, y); returns the advance in pixels.
 * ASCII 32..126 (others draw as '?'). */
float ren_2d_text(ren_ctx *r, float x, float y, const char *text, ren_rgba c);
float ren_text_width(const ren_ctx *r, const char *text);
int ren_text_height(const ren_ctx *r); /* line height, pixels */
/* Draw the batch (call once per frame after the 3-D scene). */
void ren_2d_end(ren_ctx *r);

/* --- the map and anything drawn over the scene in world coordinates ---
 * These project with the same camera the 3-D scene used (the satellite
 * map's orthographic one, or any perspective one), so a path, a waypoint
 * or the track lands where the floor under it is drawn. */

/* Where world point p falls on the target, in pixels from the top-left;
 * false when it is behind the eye or outside the depth range. */
bool ren_world_to_screen(const ren_ctx *r, const ren_camera *c, ren_pos p, float *x, float *y);
/* A polyline through n world points (segments with an end behind the eye
 * are left out). */
void ren_2d_polyline_world(ren_ctx *r, const ren_camera *c, const ren_pos *pts, int n,
                           float width, ren_rgba col);
/* The trail (ren_trail_push) as such a polyline. */
void ren_2d_trail(ren_ctx *r, const ren_camera *c, float width, ren_rgba col);
typedef enum ren_marker {
    REN_MARK_DOT,     /* a filled square */
    REN_MARK_RING,    /* a waypoint ring */
    REN_MARK_ARROW,   /* a heading arrow (the vehicle on the map) */
    REN_MARK_CROSS
} ren_marker;
/* A marker of size_px at world point p; heading (rad from north, clockwise)
 * turns the arrow, as seen on the screen. */
void ren_2d_marker_world(ren_ctx *r, const ren_camera *c, ren_pos p, ren_marker kind,
                         float size_px, double heading, ren_rgba col);
/* A scale bar of at most max_w pixels with a round length ("500 m",
 * "2 km") at (x, y) (its bottom-left), for an orthographic camera; returns
 * the metres it shows, 0 (nothing drawn) for a perspective camera. */
double ren_2d_scale_bar(ren_ctx *r, const ren_camera *c, float x, float y, float max_w,
                        ren_rgba col);
/* The elevation colour legend: the ramp over w x h with depth ticks at
 * round depths between ramp_min and ramp_max, labels under it. */
void ren_2d_legend(ren_ctx *r, float x, float y, float w, float h, float ramp_min,
                   float ramp_max, ren_rgba col);
/* The depth contour interval the map draws at this camera (m); 10 m for a
 * perspective camera. */
double ren_contour_interval(const ren_ctx *r, const ren_camera *c);

/* ------------------------------------------------------------------------
 * Pixels out
 * ---------------------------------------------------------------------- */

/* The current target as RGBA8, top row first, into rgba (width*height*4
 * bytes). Returns 0, or -1 on the NULL backend. */
int ren_read_pixels(ren_ctx *r, uint8_t *rgba, size_t size);
/* The current target as a PNG (stb_image_write, rows flipped). */
int ren_screenshot(ren_ctx *r, const char *path, ren_error *err);

/* --- benchmark support (issue 7) --- */

/* Wait until the GPU has finished every command issued so far (glFinish;
 * nothing on the NULL backend). ren_frame_end already waits on the
 * HEADLESS backend but only flushes a window's context; a benchmark calls
 * this after ren_frame_end so that a frame's time includes its GPU work on
 * every backend. render/ren_bench.c. */
void ren_finish(ren_ctx *r);
/* Make a HEADLESS context current on the calling thread again (after
 * another ren_ctx was used on it); 0, or -1 when EGL refuses. Does nothing
 * for the other backends, whose context the caller owns. Make a context
 * current before ren_destroy too when several are alive. */
int ren_make_current(ren_ctx *r);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_REN_H */
