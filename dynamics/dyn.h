/* SPDX-License-Identifier: MIT
 * dyn.h: auvsim's dynamics module, the contract.
 *
 * The full six-degree-of-freedom submarine equations of motion of the NPS AUV
 * (Lewicz 1990, chapters V-VI) in the Gertler-Hagen form, with the NPS AUV II
 * data set of Healey & Lienard (1993) as the default vehicle
 * (shared/docs/vehicle-model.md is the reference for every term).
 *
 * Conventions, once for the whole module:
 *   - SI inside: metres, seconds, radians, kilograms, newtons. The only
 *     exceptions are the propeller speed (rpm, as the data set defines it) and
 *     the vehicle file's fin limits (degrees, named *_DEG).
 *   - Body axes: x forward, y starboard, z down; origin at the centre of
 *     buoyancy. World frame: north-east-down, z = depth (positive down).
 *   - nu = [u v w p q r] are velocities relative to the water.
 *   - Attitude is a unit quaternion (body to world); Euler angles (zyx,
 *     phi theta psi) are derived from it for display and output only.
 *
 * Threads: nothing here starts a thread or holds global state. Every function
 * takes the objects it works on; a const dyn_vehicle may be read by many
 * threads at once (the engine's six equation workers do exactly that).
 */
#ifndef AUVSIM_DYN_H
#define AUVSIM_DYN_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fio.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DYN_PI 3.14159265358979323846
#define DYN_DEG (DYN_PI / 180.0) /* radians per degree */

/* ------------------------------------------------------------------------
 * Axes, force parts, actuators
 * ---------------------------------------------------------------------- */

/* The six equations of motion, in the thesis's order. */
typedef enum dyn_axis {
    DYN_SURGE, /* X, force along body x */
    DYN_SWAY,  /* Y */
    DYN_HEAVE, /* Z */
    DYN_ROLL,  /* K, moment about body x */
    DYN_PITCH, /* M */
    DYN_YAW,   /* N */
    DYN_AXIS_COUNT
} dyn_axis;

/* The six named parts each equation is computed in (thesis Figs 6.3-6.8). */
typedef enum dyn_part {
    DYN_PART_NEWTON_EULER,    /* rigid-body velocity products */
    DYN_PART_ANGULAR_ANGULAR, /* hydrodynamic terms in p, q, r products */
    DYN_PART_LINEAR_ANGULAR,  /* hydrodynamic terms in (u v w) x (p q r) */
    DYN_PART_LINEAR_LINEAR,   /* hydrodynamic linear-linear, control surfaces, propeller */
    DYN_PART_CROSS_FLOW,      /* cross-flow drag integrated over the hull stations */
    DYN_PART_HYDROSTATIC,     /* weight and buoyancy (from the submerged stations
                                 when the hull reaches the free surface) */
    DYN_PART_CONSTRAINT,      /* constraints and contact: walls, floor, surface
                                 ceiling (dyn_constraints.c, docs/constraints.md) */
    DYN_PART_COUNT
} dyn_part;

/* Actuators: their states are part of the integrated state. */
typedef enum dyn_actuator {
    DYN_ACT_RUDDER,   /* dr, rad; + turns the vehicle to port */
    DYN_ACT_STERN,    /* ds, rad; + pitches the nose down */
    DYN_ACT_BOW_PORT, /* dbp, rad; + pitches the nose up */
    DYN_ACT_BOW_STBD, /* dbs, rad */
    DYN_ACT_RPM,      /* n, propeller speed in rpm */
    DYN_ACT_COUNT
} dyn_actuator;

/* Human names: "surge" ... "yaw"; "Newton-Euler" ... "hydrostatic";
 * "rudder", "stern", "bow_port", "bow_stbd", "rpm". */
const char *dyn_axis_name(dyn_axis axis);
const char *dyn_part_name(dyn_part part);
const char *dyn_actuator_name(dyn_actuator act);

/* ------------------------------------------------------------------------
 * Vehicle parameters
 * ---------------------------------------------------------------------- */

/* Every scalar a vehicle file may set, as X(name, kind, default, doc).
 * kind: DYN_PK_GEOM (required), DYN_PK_COEF (nondimensional coefficient,
 * 0 when absent), DYN_PK_OPT (optional with the stated default).
 * The names are exactly those of shared/docs/interfaces.md and
 * vehicle-model.md. */
#define DYN_PARAM_LIST(X)                                                          \
    X(L, DYN_PK_GEOM, 0, "hull length, m")                                         \
    X(g, DYN_PK_GEOM, 0, "gravity, m/s^2")                                         \
    X(W, DYN_PK_GEOM, 0, "weight, N")                                              \
    X(B, DYN_PK_GEOM, 0, "buoyancy, N")                                            \
    X(rho, DYN_PK_GEOM, 0, "water density, kg/m^3")                                \
    X(xG, DYN_PK_GEOM, 0, "centre of gravity x, m")                                \
    X(yG, DYN_PK_GEOM, 0, "centre of gravity y, m")                                \
    X(zG, DYN_PK_GEOM, 0, "centre of gravity z, m")                                \
    X(xB, DYN_PK_GEOM, 0, "centre of buoyancy x, m")                               \
    X(yB, DYN_PK_GEOM, 0, "centre of buoyancy y, m")                               \
    X(zB, DYN_PK_GEOM, 0, "centre of buoyancy z, m")                               \
    X(Ix, DYN_PK_GEOM, 0, "roll inertia about the origin, kg m^2")                 \
    X(Iy, DYN_PK_GEOM, 0, "pitch inertia, kg m^2")                                 \
    X(Iz, DYN_PK_GEOM, 0, "yaw inertia, kg m^2")                                   \
    X(Ixy, DYN_PK_GEOM, 0, "product of inertia, kg m^2")                           \
    X(Iyz, DYN_PK_GEOM, 0, "product of inertia, kg m^2")                           \
    X(Ixz, DYN_PK_GEOM, 0, "product of inertia, kg m^2")                           \
    X(Cdy, DYN_PK_GEOM, 0, "sway cross-flow drag coefficient")                     \
    X(Cdz, DYN_PK_GEOM, 0, "heave cross-flow drag coefficient")                    \
    X(Cd0, DYN_PK_GEOM, 0, "axial resistance/propulsion coefficient")              \
    X(RPM_MAX, DYN_PK_GEOM, 0, "propeller speed limit, rpm (both directions)")     \
    X(RUDDER_MAX_DEG, DYN_PK_OPT, 20, "rudder deflection limit, degrees")          \
    X(STERN_MAX_DEG, DYN_PK_OPT, 20, "stern plane deflection limit, degrees")      \
    X(BOW_MAX_DEG, DYN_PK_OPT, 20, "bow plane deflection limit, degrees")          \
    X(T_FIN, DYN_PK_OPT, 0.1, "fin actuator time constant, s")                     \
    X(T_RPM, DYN_PK_OPT, 0.1, "propeller speed time constant, s")                  \
    X(Xudot, DYN_PK_COEF, 0, "")                                                   \
    X(Xpp, DYN_PK_COEF, 0, "")                                                     \
    X(Xqq, DYN_PK_COEF, 0, "")                                                     \
    X(Xrr, DYN_PK_COEF, 0, "")                                                     \
    X(Xpr, DYN_PK_COEF, 0, "")                                                     \
    X(Xwq, DYN_PK_COEF, 0, "")                                                     \
    X(Xvp, DYN_PK_COEF, 0, "")                                                     \
    X(Xvr, DYN_PK_COEF, 0, "")                                                     \
    X(Xvv, DYN_PK_COEF, 0, "")                                                     \
    X(Xww, DYN_PK_COEF, 0, "")                                                     \
    X(Xqds, DYN_PK_COEF, 0, "")                                                    \
    X(Xqdb2, DYN_PK_COEF, 0, "")                                                   \
    X(Xrdr, DYN_PK_COEF, 0, "")                                                    \
    X(Xvdr, DYN_PK_COEF, 0, "")                                                    \
    X(Xwds, DYN_PK_COEF, 0, "")                                                    \
    X(Xwdb2, DYN_PK_COEF, 0, "")                                                   \
    X(Xdsds, DYN_PK_COEF, 0, "")                                                   \
    X(Xdrdr, DYN_PK_COEF, 0, "")                                                   \
    X(Xqdsn, DYN_PK_COEF, 0, "")                                                   \
    X(Xwdsn, DYN_PK_COEF, 0, "")                                                   \
    X(Xdsdsn, DYN_PK_COEF, 0, "")                                                  \
    X(Yvdot, DYN_PK_COEF, 0, "")                                                   \
    X(Ypdot, DYN_PK_COEF, 0, "")                                                   \
    X(Yrdot, DYN_PK_COEF, 0, "")                                                   \
    X(Ypq, DYN_PK_COEF, 0, "")                                                     \
    X(Yqr, DYN_PK_COEF, 0, "")                                                     \
    X(Yp, DYN_PK_COEF, 0, "")                                                      \
    X(Yr, DYN_PK_COEF, 0, "")                                                      \
    X(Yvq, DYN_PK_COEF, 0, "")                                                     \
    X(Ywp, DYN_PK_COEF, 0, "")                                                     \
    X(Ywr, DYN_PK_COEF, 0, "")                                                     \
    X(Yv, DYN_PK_COEF, 0, "")                                                      \
    X(Yvw, DYN_PK_COEF, 0, "")                                                     \
    X(Ydr, DYN_PK_COEF, 0, "")                                                     \
    X(Zwdot, DYN_PK_COEF, 0, "")                                                   \
    X(Zqdot, DYN_PK_COEF, 0, "")                                                   \
    X(Zpp, DYN_PK_COEF, 0, "")                                                     \
    X(Zpr, DYN_PK_COEF, 0, "")                                                     \
    X(Zrr, DYN_PK_COEF, 0, "")                                                     \
    X(Zq, DYN_PK_COEF, 0, "")                                                      \
    X(Zvp, DYN_PK_COEF, 0, "")                                                     \
    X(Zvr, DYN_PK_COEF, 0, "")                                                     \
    X(Zw, DYN_PK_COEF, 0, "")                                                      \
    X(Zvv, DYN_PK_COEF, 0, "")                                                     \
    X(Zds, DYN_PK_COEF, 0, "")                                                     \
    X(Zdb2, DYN_PK_COEF, 0, "")                                                    \
    X(Zqn, DYN_PK_COEF, 0, "")                                                     \
    X(Zwn, DYN_PK_COEF, 0, "")                                                     \
    X(Zdsn, DYN_PK_COEF, 0, "")                                                    \
    X(Kpdot, DYN_PK_COEF, 0, "")                                                   \
    X(Kvdot, DYN_PK_COEF, 0, "")                                                   \
    X(Krdot, DYN_PK_COEF, 0, "")                                                   \
    X(Kpq, DYN_PK_COEF, 0, "")                                                     \
    X(Kqr, DYN_PK_COEF, 0, "")                                                     \
    X(Kp, DYN_PK_COEF, 0, "")                                                      \
    X(Kr, DYN_PK_COEF, 0, "")                                                      \
    X(Kvq, DYN_PK_COEF, 0, "")                                                     \
    X(Kwp, DYN_PK_COEF, 0, "")                                                     \
    X(Kwr, DYN_PK_COEF, 0, "")                                                     \
    X(Kv, DYN_PK_COEF, 0, "")                                                      \
    X(Kvw, DYN_PK_COEF, 0, "")                                                     \
    X(Kdb2, DYN_PK_COEF, 0, "")                                                    \
    X(Kpn, DYN_PK_COEF, 0, "")                                                     \
    X(Kprop, DYN_PK_COEF, 0, "")                                                   \
    X(Mqdot, DYN_PK_COEF, 0, "")                                                   \
    X(Mwdot, DYN_PK_COEF, 0, "")                                                   \
    X(Mpp, DYN_PK_COEF, 0, "")                                                     \
    X(Mpr, DYN_PK_COEF, 0, "")                                                     \
    X(Mrr, DYN_PK_COEF, 0, "")                                                     \
    X(Muq, DYN_PK_COEF, 0, "")                                                     \
    X(Mvp, DYN_PK_COEF, 0, "")                                                     \
    X(Mvr, DYN_PK_COEF, 0, "")                                                     \
    X(Muw, DYN_PK_COEF, 0, "")                                                     \
    X(Mvv, DYN_PK_COEF, 0, "")                                                     \
    X(Mds, DYN_PK_COEF, 0, "")                                                     \
    X(Mdb2, DYN_PK_COEF, 0, "")                                                    \
    X(Mqn, DYN_PK_COEF, 0, "")                                                     \
    X(Mwn, DYN_PK_COEF, 0, "")                                                     \
    X(Mdsn, DYN_PK_COEF, 0, "")                                                    \
    X(Nrdot, DYN_PK_COEF, 0, "")                                                   \
    X(Nvdot, DYN_PK_COEF, 0, "")                                                   \
    X(Npdot, DYN_PK_COEF, 0, "")                                                   \
    X(Npq, DYN_PK_COEF, 0, "")                                                     \
    X(Nqr, DYN_PK_COEF, 0, "")                                                     \
    X(Np, DYN_PK_COEF, 0, "")                                                      \
    X(Nr, DYN_PK_COEF, 0, "")                                                      \
    X(Nvq, DYN_PK_COEF, 0, "")                                                     \
    X(Nwp, DYN_PK_COEF, 0, "")                                                     \
    X(Nwr, DYN_PK_COEF, 0, "")                                                     \
    X(Nv, DYN_PK_COEF, 0, "")                                                      \
    X(Nvw, DYN_PK_COEF, 0, "")                                                     \
    X(Ndr, DYN_PK_COEF, 0, "")                                                     \
    X(Nprop, DYN_PK_COEF, 0, "")

typedef enum dyn_param_kind { DYN_PK_GEOM, DYN_PK_COEF, DYN_PK_OPT } dyn_param_kind;

/* Index of every scalar parameter: DYN_P_L, DYN_P_Xudot, ... */
typedef enum dyn_param_id {
#define DYN_PARAM_ENUM_(name, kind, def, doc) DYN_P_##name,
    DYN_PARAM_LIST(DYN_PARAM_ENUM_)
#undef DYN_PARAM_ENUM_
    DYN_PARAM_COUNT
} dyn_param_id;

/* The most hull stations a vehicle may list (the cross-flow integral's
 * resolution). A file with more is an error, not a truncation. */
#define DYN_MAX_STATIONS 256

/* A vehicle: its parameters as read from the file, plus what is derived from
 * them (mass, mass matrix and its inverse). Plain data: copy it freely.
 * Change parameters only through dyn_vehicle_set(), which re-derives. */
typedef struct dyn_vehicle {
    double p[DYN_PARAM_COUNT];   /* scalar parameters by dyn_param_id */
    int station_count;           /* >= 2 */
    double station_x[DYN_MAX_STATIONS]; /* m, strictly increasing */
    double station_h[DYN_MAX_STATIONS]; /* strip height, m (sway cross-flow) */
    double station_b[DYN_MAX_STATIONS]; /* strip breadth, m (heave cross-flow) */
    char name[64];               /* VEHICLE_NAME, or "" */

    /* Derived by dyn_vehicle_derive(). */
    double mass;       /* W / g, kg */
    double mass_matrix[6][6];  /* M = M_RB + M_A */
    double mass_inverse[6][6]; /* M^-1 by Gaussian elimination, partial pivoting */
    double mass_cond;          /* 1-norm condition estimate ||M|| ||M^-1|| */
    double act_max[DYN_ACT_COUNT]; /* limits in rad and rpm */
    double act_tau[DYN_ACT_COUNT]; /* time constants, s */
    double act_rate[DYN_ACT_COUNT]; /* 1 / act_tau, 1/s (a product per stage, not a division) */
    double r2, r3, r4, r5;     /* prime scaling rho L^k / 2, k = 2..5 */
    double wake_ct1;           /* sqrt(Ct1 + 1) - 1 of the propeller wake factor */
    /* Weight and buoyancy terms of the hydrostatic part: W - B and the
     * moment arms xG W - xB B, yG W - yB B, zG W - zB B. */
    double hs_wb, hs_x, hs_y, hs_z;
    /* M^-1 transposed (column j of M^-1 is row j here), so that M^-1 tau
     * runs down contiguous memory. */
    double mass_inverse_t[6][6];
    /* The cross-flow integral laid out for the vector units (dyn_forces.c):
     * a structure of arrays over the stations with the trapezoid weights
     * and -rho/2 folded in, padded with weightless stations (all zero) to
     * cf_count, a multiple of DYN_CF_LANES, so that the loop over them has
     * neither a remainder nor a branch. */
    int cf_count;
    double cf_x[DYN_MAX_STATIONS];  /* station x, m */
    double cf_ch[DYN_MAX_STATIONS]; /* Cdy H_k */
    double cf_cb[DYN_MAX_STATIONS]; /* Cdz B_k */
    double cf_w[DYN_MAX_STATIONS];  /* -rho/2 times the station's trapezoid weight */
    double cf_wx[DYN_MAX_STATIONS]; /* cf_w x_k */
} dyn_vehicle;

/* Stations the cross-flow loop takes at once (its accumulator lanes); the
 * sums are formed lane by lane, then the lanes added in a fixed order, so
 * the result does not depend on whether the compiler vectorises. */
#define DYN_CF_LANES 2

/* Name of a parameter ("Xudot") and its kind, default and doc text. */
const char *dyn_param_name(dyn_param_id id);
dyn_param_kind dyn_param_kind_of(dyn_param_id id);
double dyn_param_default(dyn_param_id id);
const char *dyn_param_doc(dyn_param_id id);
/* Look a name up; returns DYN_PARAM_COUNT when unknown. Case-sensitive. */
dyn_param_id dyn_param_find(const char *name);
/* The known name closest to an unknown one (edit distance), for
 * "did you mean" messages; NULL when nothing is close. Considers the
 * scalar names and STATION_X/H/B, VEHICLE_NAME. */
const char *dyn_param_suggest(const char *unknown);

/* Errors of this module: a message "file:line: what is wrong" (or without
 * the file part when there is no file). */
typedef struct dyn_error {
    char msg[512];
} dyn_error;

/* Compute everything derived from the parameters (mass, mass matrix and its
 * inverse, actuator limits). Returns 0, or -1 with err set when the
 * parameters are not physical (non-positive mass or length, inertia not
 * positive definite, mass matrix singular or ill-conditioned, ...). */
int dyn_vehicle_derive(dyn_vehicle *v, dyn_error *err);

/* Set a parameter by name at run time (the thesis's on-line editing) and
 * re-derive. Returns 0; -1 with err set (unknown name, non-finite value, or a
 * value that makes the vehicle unphysical: then v is left unchanged). */
int dyn_vehicle_set(dyn_vehicle *v, const char *name, double value, dyn_error *err);

/* ------------------------------------------------------------------------
 * Vehicle files
 *
 * A C header of `#define NAME VALUE` lines (VALUE a number, a { a, b, ... }
 * list or a "string"), comments and blank lines. The document keeps the
 * file's text so that saving an unchanged document reproduces it byte for
 * byte; changed values are rewritten in place, comments and order kept.
 * ---------------------------------------------------------------------- */

typedef struct dyn_vehicle_doc dyn_vehicle_doc;

/* Parse and validate a vehicle file into *out (derived quantities computed).
 * Returns 0 and, when doc_out is not NULL, the document (for saving back);
 * or -1 with err set to "path:line: message". */
int dyn_vehicle_load(const char *path, dyn_vehicle *out, dyn_vehicle_doc **doc_out,
                     dyn_error *err);
/* The same from text in memory; `path` is used in messages only. */
int dyn_vehicle_parse(const char *text, size_t len, const char *path, dyn_vehicle *out,
                      dyn_vehicle_doc **doc_out, dyn_error *err);
/* Write v through the document: every value that differs from the text's is
 * rewritten, names absent from the file are appended (only when their value
 * differs from the default they were given, so an unchanged vehicle is
 * reproduced byte for byte); doc NULL writes a complete new file. Written
 * to a temporary file in the same directory, fsync'd and renamed, so a
 * failure leaves the old file intact. Returns 0 or -1 with err set. */
int dyn_vehicle_save(const dyn_vehicle_doc *doc, const dyn_vehicle *v, const char *path,
                     dyn_error *err);
/* The default vehicle (vehicles/nps_auv2.h) as compiled into the program;
 * parse it with the name DYN_DEFAULT_VEHICLE_NAME. */
const char *dyn_default_vehicle_text(size_t *len);
#define DYN_DEFAULT_VEHICLE_NAME "vehicles/nps_auv2.h"
/* Load the vehicle file at path, or the built-in default when path is NULL. */
int dyn_vehicle_load_or_default(const char *path, dyn_vehicle *out, dyn_error *err);

/* Names that were defaulted (coefficients and options absent from the
 * file), as a ", "-separated list in buf (truncated to size); returns their
 * count. */
int dyn_vehicle_doc_defaulted(const dyn_vehicle_doc *doc, char *buf, size_t size);
void dyn_vehicle_doc_free(dyn_vehicle_doc *doc);

/* ------------------------------------------------------------------------
 * State, commands, environment
 * ---------------------------------------------------------------------- */

/* The integrated state of one vehicle. */
typedef struct dyn_state {
    double pos[3];  /* world NED position of the body origin, m (z = depth) */
    double quat[4]; /* attitude, unit quaternion w, x, y, z (body -> world) */
    double nu[6];   /* u v w (m/s) p q r (rad/s), relative to the water */
    double act[DYN_ACT_COUNT]; /* actuator states: rad, rad, rad, rad, rpm */
} dyn_state;

/* Commanded actuator values (rad and rpm); the states follow them with
 * first-order lags. */
typedef struct dyn_command {
    double act[DYN_ACT_COUNT];
} dyn_command;

/* Bottom and wall materials (docs/constraints.md has their contact
 * parameters: stiffness, damping, restitution, friction). */
typedef enum dyn_material {
    DYN_MAT_SAND,
    DYN_MAT_ROCK,
    DYN_MAT_SILT,     /* soft and sticky: the hull sinks in and is held */
    DYN_MAT_CONCRETE, /* the pool's walls and floor */
    DYN_MAT_SURFACE,  /* the free surface's ceiling (broaching beyond the freeboard) */
    DYN_MAT_COUNT
} dyn_material;
/* "sand", "rock", "silt", "concrete", "surface". */
const char *dyn_material_name(dyn_material m);

/* The sea floor under world (x north, y east): writes its depth (m, positive
 * down), its unit normal (world NED, pointing up out of the floor: n[2] < 0)
 * and its material (dyn_material); returns 0 where there is no floor. Called
 * from every thread that steps vehicles, at once: it must be pure (read-only
 * data behind ctx). */
typedef int dyn_floor_fn(void *ctx, double x, double y, double *depth, double normal[3],
                         int *material);
/* The broad phase's question to the floor (optional): a depth no shallower
 * than the floor dyn_floor_fn gives at any (x, y) of the box [xmin, xmax] x
 * [ymin, ymax] (-INFINITY when it cannot say). The contacts ask it once per
 * evaluation and query the floor only at the points that may reach it; the
 * results are bit-identical to asking at every point (docs/constraints.md,
 * "Broad phase"). Same ctx as the floor; pure, called from every thread. */
typedef double dyn_floor_bound_fn(void *ctx, double xmin, double ymin, double xmax,
                                  double ymax);
/* What a floor query read of the floor's data (a grid cell, its posts and
 * their decoded normals), kept so that the next query nearby answers
 * without reading it again. Opaque to the dynamics; `valid` 0 before the
 * first query. One per caller and thread (never shared). */
typedef struct dyn_floor_cache {
    int valid;
    double data[16];
} dyn_floor_cache;
/* The floor through a cache (optional, beside dyn_floor_fn): for every
 * (x, y) exactly dyn_floor_fn's answer, bit for bit, whatever the cache
 * held; it reads the floor's data only when (x, y) is outside what the
 * cache holds, and then refills it. The contacts query a vehicle's stations
 * and fin tips through one cache per evaluation, so that a hull over one
 * grid cell reads the grid once (docs/constraints.md, "Floor queries"). */
typedef int dyn_floor_cached_fn(void *ctx, dyn_floor_cache *cache, double x, double y,
                                double *depth, double normal[3], int *material);

/* Contact features: which obstacle a contact is with. */
typedef enum dyn_feature {
    DYN_FEAT_WALL_SOUTH, /* pool wall at x = pool_min[0] */
    DYN_FEAT_WALL_NORTH, /* x = pool_max[0] */
    DYN_FEAT_WALL_WEST,  /* y = pool_min[1] */
    DYN_FEAT_WALL_EAST,  /* y = pool_max[1] */
    DYN_FEAT_POOL_FLOOR, /* z = pool_floor */
    DYN_FEAT_FLOOR,      /* the sea floor of env->floor */
    DYN_FEAT_SURFACE,    /* the surface ceiling */
    DYN_FEAT_OBSTACLE,   /* one of env->obstacles (dyn_contact.obstacle says which) */
    DYN_FEAT_COUNT
} dyn_feature;
const char *dyn_feature_name(dyn_feature f); /* "south wall", ..., "surface", "obstacle" */

typedef struct dyn_obstacle dyn_obstacle; /* below, "Obstacles" */

/* The water the vehicle moves in, and the world it is bounded by. All zero
 * (as `dyn_env e = {{0}}` makes it) is the open world of interfaces.md: no
 * surface, no floor, no walls, exactly the textbook equations. The world is
 * shared read-only by every thread during steps. */
/* A current field (optional): the water's velocity (world NED, m/s) at world
 * point pos at time t (s). Pure (read-only data behind ctx): called from
 * every thread that steps vehicles, at once. */
typedef void dyn_current_fn(void *ctx, double t, const double pos[3], double out[3]);

typedef struct dyn_env {
    double current[3]; /* world-frame current velocity (north, east, down), m/s */
    /* The free surface at z = 0: buoyancy from the submerged part of each
     * station when the hull reaches it, and a ceiling at z = -freeboard
     * that no part of the vehicle passes (docs/constraints.md). */
    int surface;
    double freeboard;  /* m: dyn_vehicle_freeboard() of the vehicle */
    /* A box of walls and a floor (the NPS pool): x in [pool_min[0],
     * pool_max[0]], y in [pool_min[1], pool_max[1]], floor at depth
     * pool_floor; concrete. */
    int pool;
    double pool_min[2], pool_max[2], pool_floor;
    /* A sea floor (bathymetry) by callback, NULL for none. */
    dyn_floor_fn *floor;
    void *floor_ctx;
    /* The same floor through a cache, NULL for none (then every query reads
     * the floor afresh); same ctx. */
    dyn_floor_cached_fn *floor_cached;
    /* Its shallowest depth within a box, NULL for none (then every contact
     * point queries the floor at every evaluation). */
    dyn_floor_bound_fn *floor_shallowest;
    /* A current that changes in time and space, NULL for none (then
     * `current` is the constant current). A step evaluates it once, at the
     * body origin's position at the step's start and at time t, and holds it
     * over the step (every stage and the contacts see that value, as they see
     * `current`): the field changes over minutes and hundreds of metres, a
     * step lasts 0.01 s and moves 2 cm. The inertial force of the water's own
     * acceleration is left out (docs/autonomy.md, "Changing currents"). */
    dyn_current_fn *current_fn;
    void *current_ctx;
    double t; /* s: the time steps are taken at (the engine writes it before each step) */
    /* Unplanned obstacles (spheres, vertical cylinders, boxes), solid to
     * the contacts as the walls are (dyn_obstacles.c); NULL / 0 for none.
     * The array is read-only while vehicles step and outlives the env. */
    const dyn_obstacle *obstacles;
    int obstacle_count;
} dyn_env;

/* The current env gives at pos and time t: the field's, else the constant. */
void dyn_env_current_at(const dyn_env *env, double t, const double pos[3], double out[3]);

/* The NPS pool of interfaces.md (120 x 60 x 8 ft, origin at its centre at
 * the surface). */
#define DYN_POOL_LENGTH_M 36.576 /* 120 ft, along x (north) */
#define DYN_POOL_WIDTH_M 18.288  /* 60 ft, along y (east) */
#define DYN_POOL_DEPTH_M 2.4384  /* 8 ft */

/* Fill *env for a world: `surface` on or off, `pool` the NPS pool or not,
 * floor callback (may be NULL); current zero; the freeboard from v. */
void dyn_env_world(dyn_env *env, const dyn_vehicle *v, int surface, int pool,
                   dyn_floor_fn *floor, void *floor_ctx);
/* True when env bounds the vehicle (surface, pool or floor). */
int dyn_env_constrained(const dyn_env *env);
/* The largest step env allows with integrator i: 1 s for the open world;
 * in a constrained world the contact springs need dt <= 0.1 s (rk4,
 * modified-euler) or 0.02 s (euler) to stay stable, and at the vehicle's
 * top speed a step then moves the hull less than its radius, so no
 * contact is stepped over (docs/constraints.md, "No tunnelling"). */
double dyn_env_max_dt(const dyn_env *env, int integrator /* dyn_integrator */);

/* A state at rest at the origin, level, heading north. */
dyn_state dyn_state_zero(void);
/* Build a state from Euler angles (rad), body velocities and actuators. */
void dyn_state_set_euler(dyn_state *s, double phi, double theta, double psi);
/* Euler angles (zyx) of the attitude: phi in (-pi, pi], theta in [-pi/2, pi/2],
 * psi in (-pi, pi]. Right at every attitude: at theta = +-pi/2 (where roll and
 * yaw are one rotation) roll is reported 0 and the whole rotation as yaw. */
void dyn_state_euler(const dyn_state *s, double *phi, double *theta, double *psi);
/* Heading in [0, 2 pi) for display. */
double dyn_heading(const dyn_state *s);
/* psi brought next to prev (within pi), so that output angles are continuous
 * through north rather than wrapping. */
double dyn_angle_unwrap(double prev, double psi);
/* Body-to-world rotation matrix R (world = R body), row-major. */
void dyn_state_rotation(const dyn_state *s, double R[3][3]);
/* The thesis's homogeneous transform (H-matrix): rotation and position,
 * column-major 4x4 as OpenGL and cglm take it, world = H * [body; 1]. */
void dyn_state_hmatrix(const dyn_state *s, double H[16]);
/* Current expressed in body axes for this attitude. */
void dyn_current_body(const dyn_state *s, const dyn_env *env, double out[3]);

/* ------------------------------------------------------------------------
 * Forces: the six equations in six parts
 * ---------------------------------------------------------------------- */

/* One contact point of the hull or a fin with an obstacle. */
typedef struct dyn_contact {
    double point[3];  /* world position of the deepest point, m */
    double normal[3]; /* world unit normal, out of the obstacle into the water */
    double depth;     /* penetration along the normal, m (> 0) */
    double speed;     /* approach speed along the normal, m/s (> 0: closing) */
    double force;     /* normal force, N (negative: silt holding the hull) */
    int material;     /* dyn_material */
    int feature;      /* dyn_feature */
    int body_point;   /* station index, or DYN_MAX_STATIONS + fin index */
    int obstacle;     /* DYN_FEAT_OBSTACLE: the index into env->obstacles, else -1 */
} dyn_contact;

/* Contacts kept per evaluation, the deepest first (the force sums use all). */
#define DYN_KIN_CONTACTS 4

/* What the constraints found at one state: kept in dyn_kin for the
 * equations and copied into dyn_forces for display and events. */
typedef struct dyn_contact_set {
    int count;             /* contact points found (all of them) */
    unsigned features;     /* bit per dyn_feature in contact */
    int kept;              /* entries of c[] filled (<= DYN_KIN_CONTACTS) */
    dyn_contact c[DYN_KIN_CONTACTS];
} dyn_contact_set;

/* Everything one force evaluation needs, prepared once per evaluation by
 * dyn_kin_prepare() and then read (only) by the six equations. */
typedef struct dyn_kin {
    double nu[6];               /* u v w p q r relative to water */
    double act[DYN_ACT_COUNT];  /* actuator values used by the forces (clamped) */
    /* Attitude as the hydrostatics use it: the world down axis in body
     * coordinates, (-sin th, cos th sin ph, cos th cos ph). Taken from the
     * rotation directly, so there is no Euler singularity. */
    double sth, cth_sph, cth_cph;
    double eps;                 /* propeller wake factor (vehicle-model.md) */
    double xprop;               /* propulsion coefficient Xprop */
    /* Cross-flow drag integrals over the stations, for sway, heave, pitch
     * and yaw: like the thesis, computed once before the equations (one
     * pass over the stations instead of four). */
    double cross_flow[4];
    /* Constraints (dyn_constraints.c), prepared from the world. */
    int surface_active; /* the hull reaches the free surface: the hydrostatic
                           part uses the per-station buoyancy below */
    double buoy_f[3];   /* buoyancy of the submerged stations, body axes, N */
    double buoy_m[3];   /* its moment about the body origin, N m */
    double contact_f[3]; /* resultant of the contact forces, body axes, N */
    double contact_m[3]; /* their moment about the body origin, N m */
    dyn_contact_set contacts;
    /* The speed multiplying the hydrodynamic terms linear in u: u, or |u|
     * astern in bounded worlds (docs/constraints.md, "Astern"). */
    double u_lin;
} dyn_kin;

/* The sea floor under one point, as the contacts sampled it. */
typedef struct dyn_floor_sample {
    int sampled;      /* 1: the fields below hold a query of env->floor at (x, y) */
    int has_floor;    /* 1: there is a floor there (the callback returned 1) */
    double x, y;      /* world point queried, m */
    double depth;     /* floor depth, m, positive down */
    double normal[3]; /* world unit normal, up out of the floor */
    int material;     /* dyn_material */
} dyn_floor_sample;

/* Forces and moments of one evaluation, by equation and part. */
typedef struct dyn_forces {
    double part[DYN_AXIS_COUNT][DYN_PART_COUNT]; /* N or N m */
    double tau[DYN_AXIS_COUNT];    /* sum of the parts, in part order */
    double nu_dot[DYN_AXIS_COUNT]; /* M^-1 tau */
    dyn_contact_set contacts;      /* the contacts of this evaluation */
    /* Set by a step's forces_out (dyn_step, dyn_stepper_finish): the floor
     * under the body origin at the state the step returns, which the
     * contact solver samples (through the cell it has just read for the
     * stations) whenever the floor is within the vehicle's reach there;
     * `sampled` 0 otherwise (no floor in reach, no floor in the world).
     * It is the next step's starting state, so a controller running before
     * that step reads its altimeter here instead of querying the floor
     * again: dyn_floor_under(). */
    dyn_floor_sample floor;
} dyn_forces;

/* env NULL is the open world. */
void dyn_kin_prepare(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                     dyn_kin *k);
/* One equation's six parts. Pure: reads v and k only, so the six equations
 * may run on six threads at once. */
void dyn_equation_eval(const dyn_vehicle *v, const dyn_kin *k, dyn_axis axis,
                       double parts[DYN_PART_COUNT]);
/* All six equations at once (what the serial path runs): bit for bit the
 * six dyn_equation_eval() results, with the work common to them done once. */
void dyn_equations_all(const dyn_vehicle *v, const dyn_kin *k,
                       double parts[DYN_AXIS_COUNT][DYN_PART_COUNT]);
/* Sum the parts in fixed order and solve nu_dot = M^-1 tau. */
void dyn_forces_finish(const dyn_vehicle *v, dyn_forces *f);
/* All six equations, serially. */
void dyn_forces_eval(const dyn_vehicle *v, const dyn_state *s, dyn_forces *f);

/* How the six equations of one evaluation are run: serially by default, or by
 * the engine's equation workers. The callback must fill parts[axis][part] for
 * every axis with exactly dyn_equation_eval()'s results. */
typedef void dyn_equations_fn(void *ctx, const dyn_vehicle *v, const dyn_kin *k,
                              double parts[DYN_AXIS_COUNT][DYN_PART_COUNT]);

/* ------------------------------------------------------------------------
 * Integration
 * ---------------------------------------------------------------------- */

typedef enum dyn_integrator {
    DYN_EULER,          /* explicit Euler */
    DYN_MODIFIED_EULER, /* the thesis's Fig 6.11: v += a dt; dx = v dt + a dt^2 / 2 */
    DYN_RK4,            /* classical fourth-order Runge-Kutta */
    DYN_INTEGRATOR_COUNT
} dyn_integrator;

const char *dyn_integrator_name(dyn_integrator i);
/* "rk4", "euler", "modified-euler"; returns DYN_INTEGRATOR_COUNT if unknown. */
dyn_integrator dyn_integrator_find(const char *name);
/* Force evaluations per step: 1, 1, 4. */
int dyn_integrator_stages(dyn_integrator i);

/* Outcome of a step. */
typedef enum dyn_status {
    DYN_OK = 0,
    DYN_NONFINITE, /* a NaN or inf appeared: the state is left as it was */
} dyn_status;

/* Time derivative of the state: what an integrator stage evaluates. f gets
 * the force breakdown (may be NULL). eq NULL means serial. */
typedef struct dyn_deriv {
    double pos_dot[3];
    double quat_dot[4];
    double nu_dot[6];
    double act_dot[DYN_ACT_COUNT];
} dyn_deriv;
void dyn_derivative(const dyn_vehicle *v, const dyn_state *s, const dyn_command *cmd,
                    const dyn_env *env, dyn_deriv *d, dyn_forces *f, dyn_equations_fn *eq,
                    void *eq_ctx);

/* Advance *s by dt with the given integrator. forces_out (may be NULL) gets
 * the breakdown at the start of the step (the first stage). On a NaN or inf
 * the state is not changed and err (may be NULL) names the time-independent
 * cause: the equation and part that produced it, or the state component. */
dyn_status dyn_step(const dyn_vehicle *v, dyn_state *s, const dyn_command *cmd,
                    const dyn_env *env, double dt, dyn_integrator integ, dyn_forces *forces_out,
                    dyn_equations_fn *eq, void *eq_ctx, dyn_error *err);

/* The same step taken apart, for callers that schedule the work themselves
 * (the engine runs the six equations of many vehicles on worker threads):
 *
 *   dyn_stepper_begin(&st, v, s, env);
 *   for (k = 0; k < dyn_integrator_stages(integ); k++) {
 *       for each axis: dyn_equation_eval(v, &st.kin, axis, st.f.part[axis]);
 *       if (dyn_stepper_stage(&st, v, cmd, env, dt, integ, err)) -> blow-up
 *   }
 *   dyn_stepper_finish(&st, v, env, dt, integ, s, forces_out, err);
 *
 * dyn_step() is exactly this loop, so both give the same bits. */
typedef struct dyn_stepper {
    dyn_state s0;     /* state at the start of the step */
    dyn_state y;      /* state the current stage is evaluated at */
    dyn_kin kin;      /* prepared from y: what the equations read */
    dyn_forces f;     /* the current stage's parts (written by the equations) */
    dyn_forces f0;    /* the first stage's forces, for display */
    dyn_deriv k[4];   /* stage derivatives */
    int stage;
    int held;         /* env has a current field: `env` holds its value for this step */
    dyn_env env;      /* the step's world with the field's current held */
} dyn_stepper;
void dyn_stepper_begin(dyn_stepper *st, const dyn_vehicle *v, const dyn_state *s,
                       const dyn_env *env);
dyn_status dyn_stepper_stage(dyn_stepper *st, const dyn_vehicle *v, const dyn_command *cmd,
                             const dyn_env *env, double dt, dyn_integrator integ,
                             dyn_error *err);
dyn_status dyn_stepper_finish(dyn_stepper *st, const dyn_vehicle *v, const dyn_env *env,
                              double dt, dyn_integrator integ, dyn_state *out,
                              dyn_forces *forces_out, dyn_error *err);

/* ------------------------------------------------------------------------
 * Constraints: free surface, pool, sea floor (dyn_constraints.c,
 * docs/constraints.md)
 * ---------------------------------------------------------------------- */

/* The fin tips the contacts test besides the hull stations (the vehicle
 * file has no fin geometry: four stern fins at the aftmost station and two
 * bow planes at the second station from the bow, their tips at 1.5 times
 * the local hull radius). */
#define DYN_FIN_POINTS 6
void dyn_fin_points(const dyn_vehicle *v, double pts[DYN_FIN_POINTS][3]);

/* How far the highest part of the vehicle (hull or fin tip) stands above
 * the water when it floats level and at rest: from the station volumes and
 * W / B; 0 when the vehicle is heavier than its buoyancy would float. */
double dyn_vehicle_freeboard(const dyn_vehicle *v);

/* Buoyancy of the submerged part of each station (the surface at z = 0):
 * force and moment about the body origin in body axes, and the submerged
 * fraction of the hull (0..1). Continuous in the state. With the hull fully
 * submerged it is -B times the world down axis at (xB, yB, zB), which is
 * what the hydrostatic part uses then. */
void dyn_buoyancy_stations(const dyn_vehicle *v, const dyn_state *s, double force[3],
                           double moment[3], double *fraction);

/* The contacts of the vehicle at state s in env, with their forces (what
 * dyn_kin_prepare computes). Returns the contact count. */
int dyn_contacts_find(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                      dyn_contact_set *out);

/* The sea floor under the body origin of state s (its world x, y): what an
 * altimeter reads (the altitude is depth - s->pos[2]). `known` (may be
 * NULL) is a sample the step already took, dyn_forces.floor of the step that
 * returned s: used when it was sampled at exactly s's x and y, so the
 * answer is the same bits as a fresh query; otherwise env->floor is queried
 * once. Returns 1 with *out filled when there is a floor; 0 when there is
 * none (no env, no floor callback, or off the floor). The pool's floor is a
 * plane at env->pool_floor and is not included. */
int dyn_floor_under(const dyn_env *env, const dyn_state *s, const dyn_floor_sample *known,
                    dyn_floor_sample *out);

/* The lowest and highest world z of any part of the vehicle (hull sections
 * and fin tips), and the largest distance any part reaches beyond the pool
 * walls (<= 0 inside) and below env's floor (<= 0 above): what the stress
 * test checks. */
typedef struct dyn_extent {
    double z_top;        /* m, world z of the highest point (negative: above the surface) */
    double z_bottom;     /* m */
    double beyond_wall;  /* m, the most any point is outside a pool wall */
    double below_floor;  /* m, the most any point is below the floor (pool or sea) */
    int floor_material;  /* material under the point deepest below the floor */
} dyn_extent;
void dyn_vehicle_extent(const dyn_vehicle *v, const dyn_state *s, const dyn_env *env,
                        dyn_extent *out);

/* Mechanical energy of a fully submerged vehicle: 1/2 nu^T M nu (with the
 * added mass) plus the potential of weight and buoyancy at their centres,
 * J. Without input (propeller stopped) it must not grow. */
double dyn_mechanical_energy(const dyn_vehicle *v, const dyn_state *s);

/* Actuator limits. A command beyond the vehicle's limit is clipped (the
 * actuator saturates there). Returns 1 and writes the message the UI shows
 * ("rudder 25.0 deg clipped to the limit 20.0 deg") when value (rad or rpm)
 * is beyond the limit of actuator act, else 0 (buf untouched). */
int dyn_command_clip_message(const dyn_vehicle *v, int act, double value, char *buf,
                             size_t size);
/* How many of cmd's actuators are beyond their limits. */
int dyn_command_clipped_count(const dyn_vehicle *v, const dyn_command *cmd);

/* Kinetic energy 1/2 nu^T M nu (J) with the given mass matrix: tests use it
 * with the rigid-body matrix alone for the torque-free checks. */
double dyn_kinetic_energy(const double *M6x6, const double nu[6]);
/* Rigid-body mass matrix M_RB alone (no added mass). */
void dyn_rigid_body_matrix(const dyn_vehicle *v, double M[6][6]);

/* ------------------------------------------------------------------------
 * Linear algebra used by the mass matrix (exposed for tests and the UI)
 * ---------------------------------------------------------------------- */

/* Invert an n x n row-major matrix (n <= 6) by Gauss-Jordan elimination with
 * partial pivoting. Returns 0, or -1 when a pivot is zero or tiny relative
 * to the matrix (singular). */
int dyn_mat_invert(int n, const double *a, double *inv);

/* ------------------------------------------------------------------------
 * Tapes: the thesis's recorder format (interfaces.md)
 * ---------------------------------------------------------------------- */

/* Keys a tape line may set. */
typedef enum dyn_tape_key {
    DYN_TK_RUDDER = DYN_ACT_RUDDER,
    DYN_TK_STERN = DYN_ACT_STERN,
    DYN_TK_BOW_PORT = DYN_ACT_BOW_PORT,
    DYN_TK_BOW_STBD = DYN_ACT_BOW_STBD,
    DYN_TK_RPM = DYN_ACT_RPM,
    DYN_TK_COUNT
} dyn_tape_key;

/* One command change: at time t, actuator key takes value (rad or rpm). */
typedef struct dyn_tape_event {
    double t;
    int key; /* dyn_actuator */
    double value;
    int line; /* source line, for messages */
} dyn_tape_event;

/* Bounds of a tape, each checked at the parse with the line named: times
 * (change lines and `end`) at most DYN_TAPE_MAX_TIME s (116 days; with the
 * run's step count limit this keeps every step count a whole number far from
 * overflow); the init state within DYN_TAPE_MAX_POS m, DYN_TAPE_MAX_SPEED m/s,
 * DYN_TAPE_MAX_RATE deg/s and DYN_TAPE_MAX_ANGLE deg (no vehicle's state is
 * beyond them, and such a start blows up in its first step). Actuator values
 * beyond the vehicle's limits are not errors: they saturate, with a warning. */
#define DYN_TAPE_MAX_TIME 1e7
#define DYN_TAPE_MAX_POS 1e8
#define DYN_TAPE_MAX_SPEED 100.0
#define DYN_TAPE_MAX_RATE 3600.0
#define DYN_TAPE_MAX_ANGLE 360.0

/* ------------------------------------------------------------------------
 * Actuator faults (dyn_faults.c, docs/tapes.md "Faults"): a fin jammed or
 * lost, the propeller lost or limited. Struck by a tape's fault line or a
 * key in the window; they hold the commands, after whatever issued them.
 * The kinds and names are the mission's fin and propeller fault kinds
 * (gnc_fault_kind's first eight, in the same order; gnc takes their names
 * from here).
 * ---------------------------------------------------------------------- */

typedef enum dyn_fault_kind {
    DYN_FAULT_RUDDER_JAM, /* the rudder held at an angle */
    DYN_FAULT_STERN_JAM,  /* the stern planes held at an angle */
    DYN_FAULT_BOW_JAM,    /* both bow planes held at an angle */
    DYN_FAULT_RUDDER_LOST, /* no force: as a fin held at 0 */
    DYN_FAULT_STERN_LOST,
    DYN_FAULT_BOW_LOST,
    DYN_FAULT_PROP_LOST,  /* the propeller stops */
    DYN_FAULT_PROP_LIMIT, /* at most a fraction of RPM_MAX */
    DYN_FAULT_KIND_COUNT
} dyn_fault_kind;
const char *dyn_fault_kind_name(int kind);   /* "stern_jam", ...; "?" when none */
int dyn_fault_kind_find(const char *name);   /* DYN_FAULT_KIND_COUNT when none */
/* Every kind's name, joined by spaces ("rudder_jam stern_jam ..."); its length. */
size_t dyn_fault_kind_list(char *buf, size_t size);
/* The sensor faults' names (a mission's, gnc_fault_kind's after the
 * actuators' eight, in its order; one table, which gnc reads): dynamics only
 * carries them on a tape, as a record of what struck the autopilot's
 * sensors in a recorded flight (`T sensor_fault kind=K [rate=R]`). */
#define DYN_SENSOR_FAULT_COUNT 6
const char *dyn_sensor_fault_name(int i); /* "depth_dropout", ...; "?" when none */
int dyn_sensor_fault_find(const char *name); /* DYN_SENSOR_FAULT_COUNT when none */
int dyn_sensor_fault_takes_rate(int i);      /* 1 for the drifts */
enum { DYN_FAULT_TAKES_NOTHING, DYN_FAULT_TAKES_ANGLE, DYN_FAULT_TAKES_FRACTION };
int dyn_fault_kind_takes(int kind); /* which value a kind takes (angle=, fraction=) */

/* The faults in force. */
typedef struct dyn_faults {
    unsigned struck;            /* bit per dyn_fault_kind struck */
    int count;                  /* faults struck (one kind may strike twice) */
    unsigned held;              /* bit per fin actuator held */
    double hold[DYN_ACT_COUNT]; /* rad, where each held fin is held */
    double rpm_fraction;        /* of RPM_MAX, at most (1: no limit) */
} dyn_faults;
void dyn_faults_init(dyn_faults *f);
/* Strike a fault: value is the jam angle (rad) or the fraction of RPM_MAX
 * (0 <= f < 1); others ignore it. 0, or -1 for an unknown kind. */
int dyn_faults_strike(dyn_faults *f, int kind, double value);
/* The held fins at their angle (within the vehicle's limits) and the
 * propeller within its limit, whatever cmd commanded. */
void dyn_faults_apply(const dyn_faults *f, const dyn_vehicle *v, dyn_command *cmd);
/* "stern_jam 10 deg, prop_limit 50%" (empty when none); its length. */
size_t dyn_faults_describe(const dyn_faults *f, char *buf, size_t size);

/* The sensor faults struck in a flight (the window's keys, a replayed
 * tape's sensor_fault lines): carried to the snapshot, to a tape started
 * mid-flight and to the window's faults panel; never applied here. A drift
 * struck again takes the later rate. */
typedef struct dyn_sensor_faults {
    unsigned struck;                     /* bit per kind (dyn_sensor_fault_name) */
    double rate[DYN_SENSOR_FAULT_COUNT]; /* the drifts' (m/s; rad/s for the compass), else 0 */
} dyn_sensor_faults;
/* 0, or -1 for an unknown kind or a rate that is not finite. */
int dyn_sensor_faults_strike(dyn_sensor_faults *f, int kind, double rate);
/* "depth_dropout, compass_drift 0.5 deg/s" (empty when none); its length. */
size_t dyn_sensor_faults_describe(const dyn_sensor_faults *f, char *buf, size_t size);

/* A tape's fault line: kind strikes at the step starting at t. */
typedef struct dyn_tape_fault {
    double t;
    int kind;     /* dyn_fault_kind */
    double value; /* jam angle (rad) or fraction of RPM_MAX */
    int line;
} dyn_tape_fault;

/* A tape's sensor_fault line: what struck the recorded flight's sensors.
 * Nothing is applied (a tape drives the actuators; the autopilot's answer
 * is in the commands that follow): the replay reports it. */
typedef struct dyn_tape_sensor_fault {
    double t;
    int kind;     /* 0 .. DYN_SENSOR_FAULT_COUNT - 1 (dyn_sensor_fault_name) */
    double value; /* the drift's rate (m/s, or rad/s for the compass), else 0 */
    int line;
} dyn_tape_sensor_fault;

typedef struct dyn_tape {
    dyn_state init;      /* initial state (actuator states included) */
    int init_line;       /* the line of `init` (for messages) */
    dyn_command init_cmd; /* initial commands = initial actuator states */
    dyn_tape_event *events;
    int event_count;
    int event_capacity;
    int has_end;
    double end; /* the `end T` line, when has_end */
    dyn_tape_fault *faults; /* the fault lines, in file order (times never decrease) */
    int fault_count;
    int fault_capacity;
    dyn_tape_sensor_fault *sensor_faults; /* the sensor_fault lines, in file order */
    int sensor_fault_count;
    int sensor_fault_capacity;
} dyn_tape;

/* Parse a tape; 0, or -1 with err "path:line: message". Degrees and deg/s in
 * the file become radians here. */
int dyn_tape_load(const char *path, dyn_tape *tape, dyn_error *err);
int dyn_tape_parse(const char *text, size_t len, const char *path, dyn_tape *tape,
                   dyn_error *err);
void dyn_tape_free(dyn_tape *tape);
/* The run length a tape implies: its end line, else last event + 10 s (at
 * most DYN_TAPE_MAX_TIME, the longest `end` a tape may have). */
double dyn_tape_duration(const dyn_tape *tape);
/* Append an event (used by the parser and the recorder). 0 or -1 (no memory). */
int dyn_tape_push(dyn_tape *tape, double t, int key, double value, int line);

/* Recorder: writes the tape format, flushed line by line. */
/* The recorder writes to a temporary file beside its target (flushed line
 * by line: after a crash it holds everything recorded) and renames it to
 * the target when it closes. */
typedef struct dyn_tape_writer {
    fio_file out;
    double last_cmd[DYN_ACT_COUNT];
    double last_t; /* time of the last change line written (times never decrease) */
} dyn_tape_writer;
/* A state next to s (within an ulp or so: decimal degrees do not carry
 * every angle's radians, nor Euler angles every quaternion's bits) that a
 * tape's init line carries exactly: written and read back, it is itself. A
 * sim that starts a recording from it, not from s, flies what the tape
 * replays bit for bit. 0; 1 when none was found (out is the nearest tried);
 * -1 (no memory). */
int dyn_tape_init_as_read(const dyn_state *s, dyn_state *out);
int dyn_tape_writer_open(dyn_tape_writer *w, const char *path, const char *vehicle_name,
                         const dyn_state *init, dyn_error *err);
/* Write the commands of cmd that differ from the last written ones, at t. */
int dyn_tape_writer_command(dyn_tape_writer *w, double t, const dyn_command *cmd);
/* A fault line at t (`T fault kind=K [angle=|fraction=]`). */
int dyn_tape_writer_fault(dyn_tape_writer *w, double t, int kind, double value);
/* A sensor_fault line at t (kind as dyn_sensor_fault_name, value the
 * drift's rate in SI: m/s, rad/s). */
int dyn_tape_writer_sensor_fault(dyn_tape_writer *w, double t, int kind, double value);
int dyn_tape_writer_close(dyn_tape_writer *w, double end_t);

/* Plays a tape into commands: call with the start time of each integration
 * step, in order; applies every event stamped at or before t (within a
 * millionth of a step, so that t = n dt meets an event stamped n dt). */
typedef struct dyn_tape_player {
    const dyn_tape *tape;
    int next;
    int next_fault;
    int next_sensor_fault;
} dyn_tape_player;
void dyn_tape_player_init(dyn_tape_player *p, const dyn_tape *tape);
/* Returns the number of events applied to cmd. */
int dyn_tape_player_advance(dyn_tape_player *p, double t, double dt, dyn_command *cmd);
/* Strikes into f the tape's faults stamped at or before t (as the events);
 * returns how many. The caller applies f to the commands (dyn_faults_apply)
 * after the events and any controller. */
int dyn_tape_player_faults(dyn_tape_player *p, double t, double dt, dyn_faults *f);
/* The tape's sensor_fault lines stamped at or before t not yet passed: the
 * first one's index in *first; returns how many (nothing to apply: a replay
 * being recorded copies them). */
int dyn_tape_player_sensor_faults(dyn_tape_player *p, double t, double dt, int *first);

/* ------------------------------------------------------------------------
 * Obstacles (dyn_obstacles.c, docs/constraints.md "Obstacles"): a moored
 * mine, a wreck, a rock. Solid to the contacts as walls are (the same
 * springs, solver and materials), seen by ray casts (the sonar).
 * ---------------------------------------------------------------------- */

typedef enum dyn_obstacle_shape {
    DYN_OBST_SPHERE,   /* centre, radius */
    DYN_OBST_CYLINDER, /* vertical axis: centre, radius, half[2] the half height */
    DYN_OBST_BOX,      /* centre, half sizes along its own axes, turned by yaw about down */
    DYN_OBST_SHAPE_COUNT
} dyn_obstacle_shape;
const char *dyn_obstacle_shape_name(dyn_obstacle_shape s); /* "sphere", "cylinder", "box" */

/* The smallest half-extent an obstacle may have: at the top speed and the
 * largest step (0.19 m a step) no point can cross the middle of one in a
 * step, so the solver never pushes it out through the far side. */
#define DYN_OBSTACLE_MIN_HALF 0.25 /* m */

struct dyn_obstacle {
    int shape;        /* dyn_obstacle_shape */
    double c[3];      /* centre, world NED m */
    double radius;    /* sphere, cylinder, m */
    double half[3];   /* box: half length (along yaw), half width, half height; cylinder: half[2] */
    double yaw;       /* box: heading of its length axis, rad from north */
    int material;     /* dyn_material: rock, sand or concrete (hard contacts) */
    char name[32];    /* for events ("" : "obstacle N") */
    /* Derived by dyn_obstacle_finish. */
    double cyaw, syaw;
    double bound;     /* radius of a sphere about c that holds it, m */
};

/* Derive cyaw, syaw, bound. Returns 0, or -1 with a reason in why (a size
 * below DYN_OBSTACLE_MIN_HALF, not finite, a soft material). */
int dyn_obstacle_finish(dyn_obstacle *o, char *why, size_t size);
/* Signed distance from p to the obstacle's surface (m, < 0 inside) and the
 * unit outward normal at the nearest surface point. */
double dyn_obstacle_distance(const dyn_obstacle *o, const double p[3], double normal[3]);
/* The first hit of the ray p + t d (d unit), 0 <= t <= tmax: t, or
 * INFINITY for none (a ray starting inside hits at 0). */
double dyn_obstacle_ray(const dyn_obstacle *o, const double p[3], const double d[3],
                        double tmax);

/* FNV-1a hash of a state's bytes: the determinism checks compare these. */
uint64_t dyn_state_hash(const dyn_state *s, uint64_t h);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_DYN_H */
