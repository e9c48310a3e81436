/* SPDX-License-Identifier: MIT
 * net.h: auvsim's DIS link, the contract (issue 13; docs/dis.md).
 *
 * auvsim joins a Distributed Interactive Simulation exercise (IEEE
 * 1278.1-2012, protocol version 7) over UDP: its vehicles go out as Entity
 * State PDUs (dead-reckoned by the receivers, re-sent on the 5 s heartbeat
 * and whenever the receivers' dead reckoning would be off by more than 1 m
 * or 3 deg), contacts go out as Collision PDUs, and the entities of other
 * simulators (protocol versions 5 to 7) come in, dead-reckoned between
 * their updates and dropped after the 12 s time-out.
 *
 * Layers, each usable alone:
 *   - the PDU codec (net_pdu_*): big-endian encoding and checked decoding
 *     of Entity State, Collision and Remove Entity PDUs; pure functions;
 *   - geodesy (net_geo_*): world metres (NED from the world's geodetic
 *     origin, a tangent plane) to WGS84 geocentric (ECEF) and back, and body
 *     attitude to DIS orientation, through PROJ;
 *   - dead reckoning (net_dr_*): the standard algorithms and the thresholds;
 *   - the link (net_link_*): the socket, its I/O thread, the pcap log.
 *
 * Threads: the link owns one I/O thread, the only one that touches the
 * socket, PROJ and the log file. The dynamics thread hands it states through
 * a lock-free single-producer ring (net_link_publish never blocks, never
 * waits on the socket); the render thread takes the remote entities through
 * a lock-free triple buffer (net_link_remotes). Nothing is sent unless a
 * link is created.
 *
 * Units SI; world NED (x north, y east, z down = depth), body x forward,
 * y starboard, z down; angles in radians.
 */
#ifndef AUVSIM_NET_H
#define AUVSIM_NET_H

#include "dyn.h"
#include "ter.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------
 * Enumerations (SISO-REF-010) and standard values (IEEE 1278.1-2012)
 * ---------------------------------------------------------------------- */

enum {
    NET_DIS_VERSION = 7,          /* IEEE 1278.1-2012 */
    NET_PDU_ENTITY_STATE = 1,
    NET_PDU_COLLISION = 4,
    NET_PDU_REMOVE_ENTITY = 12,
    NET_FAMILY_ENTITY_INFO = 1,
    NET_FAMILY_SIMULATION_MANAGEMENT = 5,
    NET_HEADER_SIZE = 12,
    NET_ESPDU_SIZE = 144,         /* without variable parameter records */
    NET_VARPARAM_SIZE = 16,
    NET_COLLISION_SIZE = 60,
    NET_REMOVE_ENTITY_SIZE = 28,
    NET_MAX_DATAGRAM = 8192,      /* the most the link reads in one datagram */
    /* Entity type of an auvsim vehicle: Platform (1), Subsurface (4), USA
     * (225), Unmanned Underwater Vehicle (category 8), Autonomous
     * Underwater Vehicle (subcategory 1). */
    NET_KIND_PLATFORM = 1,
    NET_DOMAIN_SUBSURFACE = 4,
    NET_COUNTRY_USA = 225,
    NET_CATEGORY_UUV = 8,
    NET_SUBCATEGORY_AUV = 1,
    NET_FORCE_FRIENDLY = 1,
    /* Dead-reckoning algorithms (DRM): 1 static, 2 FPW, 3 RPW, 4 RVW, 5 FVW,
     * 6..9 their body-axis forms. auvsim sends DRM(R,V,W): the vehicle's
     * attitude changes with its body rates, position with its velocity. */
    NET_DRM_STATIC = 1,
    NET_DRM_FPW = 2,
    NET_DRM_RPW = 3,
    NET_DRM_RVW = 4,
    NET_DRM_FVW = 5,
    /* Appearance bit 23: the entity is deactivated (its last PDU). */
    NET_APPEARANCE_DEACTIVATED = 1u << 23,
    NET_APPEARANCE_FROZEN = 1u << 21,
};

#define NET_HEARTBEAT_S 5.0        /* HBT_ESPDU_PLATFORM_SURFACE... 5 s */
#define NET_TIMEOUT_S 12.0         /* heartbeat x HBT_TIMEOUT_MPLIER (2.4) */
#define NET_POS_THRESHOLD_M 1.0    /* DRA_POS_THRSH_DFLT */
#define NET_ORI_THRESHOLD_DEG 3.0  /* DRA_ORIENT_THRSH_DFLT */

/* ------------------------------------------------------------------------
 * PDUs
 * ---------------------------------------------------------------------- */

typedef struct net_entity_id {
    uint16_t site, app, entity;
} net_entity_id;

typedef struct net_entity_type {
    uint8_t kind, domain;
    uint16_t country;
    uint8_t category, subcategory, specific, extra;
} net_entity_type;

/* The type auvsim's vehicles carry (see the enum above). */
net_entity_type net_auv_type(void);

typedef struct net_header {
    uint8_t version, exercise, type, family;
    uint32_t timestamp; /* DIS time stamp: bit 0 = 1 absolute, 0 relative */
    uint16_t length;    /* bytes of the whole PDU */
    uint8_t status;     /* v7 PDU status; v5/v6 padding */
} net_header;

typedef struct net_espdu {
    net_header h;
    net_entity_id id;
    uint8_t force;
    uint8_t var_params; /* count of 16-byte variable parameter records (skipped) */
    net_entity_type type, alt_type;
    float vel[3];       /* ECEF m/s */
    double loc[3];      /* ECEF m */
    float ori[3];       /* psi, theta, phi: body relative to ECEF, rad */
    uint32_t appearance;
    uint8_t dr_algorithm;
    uint8_t dr_other[15];
    float dr_acc[3];    /* linear acceleration (ECEF, or body for 6..9), m/s^2 */
    float dr_angvel[3]; /* body-axis angular velocity, rad/s */
    uint8_t marking_charset; /* 1 = ASCII */
    char marking[12];   /* 11 characters and a NUL */
    uint32_t capabilities;
} net_espdu;

typedef struct net_collision {
    net_header h;
    net_entity_id issuing, colliding; /* colliding (0,0,0): not an entity (the floor, a wall) */
    net_entity_id event;              /* site, app, event number */
    uint8_t collision_type;           /* 0 inelastic, 1 elastic */
    float vel[3];                     /* the issuing entity's velocity, ECEF m/s */
    float mass;                       /* kg */
    float location[3];                /* where it hit, in the issuing entity's body axes, m */
} net_collision;

typedef struct net_remove_entity {
    net_header h;
    net_entity_id originating, receiving;
    uint32_t request_id;
} net_remove_entity;

/* Why a datagram (or one PDU of it) was dropped. */
typedef enum net_bad {
    NET_OK = 0,
    NET_BAD_SHORT,     /* fewer bytes than a PDU header */
    NET_BAD_TRUNCATED, /* the header's length runs past the datagram */
    NET_BAD_LENGTH,    /* the length does not fit the PDU type */
    NET_BAD_VERSION,   /* a protocol version other than 5, 6, 7 */
    NET_BAD_VALUE,     /* NaN or inf where numbers must be finite */
    NET_IGNORED,       /* well formed, but a PDU type auvsim does not use */
    NET_BAD_COUNT
} net_bad;
const char *net_bad_name(net_bad b); /* "short", "truncated", ... */

typedef struct net_pdu {
    uint8_t type; /* NET_PDU_* */
    net_header h;
    union {
        net_espdu es;
        net_collision col;
        net_remove_entity rm;
    } u;
} net_pdu;

/* Encode into buf (at least the PDU's size); returns the bytes written. The
 * header's length is set from the PDU. */
size_t net_espdu_encode(const net_espdu *p, uint8_t *buf, size_t cap);
size_t net_collision_encode(const net_collision *p, uint8_t *buf, size_t cap);
size_t net_remove_entity_encode(const net_remove_entity *p, uint8_t *buf, size_t cap);

/* Decode the PDU at the start of buf[0..n). On NET_OK or NET_IGNORED,
 * *used is its length (a datagram may carry several PDUs one after the
 * other). Never reads past buf + n. */
net_bad net_pdu_decode(const uint8_t *buf, size_t n, net_pdu *out, size_t *used);

/* DIS relative time stamp for a time in seconds (its part past the hour),
 * and back (seconds past the hour). */
uint32_t net_timestamp_relative(double t);
double net_timestamp_seconds(uint32_t ts);

/* ------------------------------------------------------------------------
 * Geodesy (PROJ)
 * ---------------------------------------------------------------------- */

/* How a net_origin's height is meant. The world's z = 0 is mean sea level:
 * by default h is the height above it (EGM96, through PROJ's vgridshift on
 * Debian proj-data's egm96_15.gtx), and the geoid undulation N there is
 * added to reach the WGS84 ellipsoidal height that DIS carries. */
typedef enum net_height_ref {
    NET_HEIGHT_MSL = 0,       /* h above mean sea level (the geoid) */
    NET_HEIGHT_ELLIPSOID = 1, /* h above the WGS84 ellipsoid, no geoid */
} net_height_ref;

/* The EGM96 grid the geoid comes from (a file PROJ finds in its data
 * directories). */
#define NET_GEOID_GRID "egm96_15.gtx"

/* A world's geodetic origin: WGS84 latitude, longitude (deg) and height
 * (m, above mean sea level unless `height_ref` says the ellipsoid) of the
 * world's (0, 0, 0). */
typedef struct net_origin {
    double lat, lon, h;
    char source[160]; /* where it came from, for messages and docs */
    net_height_ref height_ref;
} net_origin;

/* The EGM96 geoid undulation N (m, geoid above the WGS84 ellipsoid) at a
 * place, from PROJ (vgridshift, NET_GEOID_GRID). -1 with err set when PROJ
 * cannot find or read the grid. */
int net_geoid_undulation(double lat, double lon, double *n, char *err, size_t err_size);

/* Stated origins (docs/dis.md): the built-in bay is a Monterey-Bay-like
 * floor whose origin is put on the real bay's inner shelf, west of the
 * Monterey Canyon head; the pool is the NPS pool in Monterey. open and sea
 * worlds take the bay's origin. */
net_origin net_origin_bay(void);
net_origin net_origin_pool(void);

/* The origin of a loaded terrain grid: its georeference at world (0, 0),
 * converted to WGS84 with PROJ (geographic grids in degrees; projected
 * grids through their CRS name). -1 with err set when the grid has no
 * georeference or PROJ does not know its CRS. */
int net_origin_from_grid(const ter_grid *g, net_origin *out, char *err, size_t err_size);

/* The origin of a world by name (docs/dis.md): "pool" the NPS pool; the
 * built-in worlds ("open", "sea", "bay", "flat") the bay's; any other (a
 * terrain file) its grid's georeference. -1 with err set. */
int net_origin_for_world(const char *name, const ter_grid *grid, net_origin *out, char *err,
                         size_t err_size);

typedef struct net_geo net_geo;

/* PROJ objects for one origin; one thread at a time (each has its own PROJ
 * context). NULL with err set if PROJ refuses. For an origin above mean sea
 * level, the world's z = 0 plane is put on the geoid at the origin: its
 * ellipsoidal height is h + N there. When the geoid grid is missing, the
 * geo falls back to the ellipsoid (h taken as ellipsoidal) and says so
 * through net_geo_geoid. */
net_geo *net_geo_create(const net_origin *o, char *err, size_t err_size);
/* What net_geo_create did about the geoid: NET_GEOID_APPLIED with *n the
 * undulation added, NET_GEOID_NOT_ASKED (an ellipsoidal origin), or
 * NET_GEOID_MISSING (the grid could not be read: heights are ellipsoidal;
 * `why`, when not NULL, gets PROJ's reason). */
typedef enum net_geoid_state {
    NET_GEOID_APPLIED = 0,
    NET_GEOID_NOT_ASKED,
    NET_GEOID_MISSING,
} net_geoid_state;
net_geoid_state net_geo_geoid(const net_geo *g, double *n, char *why, size_t why_size);
void net_geo_destroy(net_geo *g);
/* World NED metres <-> ECEF metres (an exact affine map: the world is the
 * tangent plane at the origin, PROJ's topocentric conversion). */
int net_geo_world_to_ecef(net_geo *g, const double world[3], double ecef[3]);
int net_geo_ecef_to_world(net_geo *g, const double ecef[3], double world[3]);
/* The rotation from world NED axes to ECEF axes (row-major 3x3). */
void net_geo_world_axes(const net_geo *g, double r_ecef_world[9]);
/* Body attitude (rotation body -> world, row-major) <-> DIS orientation
 * (psi, theta, phi: the z-y-x Euler angles of the body relative to ECEF). */
void net_geo_orientation_to_dis(const net_geo *g, const double r_world_body[9], double ori[3]);
void net_geo_orientation_from_dis(const net_geo *g, const double ori[3], double r_world_body[9]);

/* Rotation helpers (row-major 3x3). */
void net_rot_from_quat(const double q[4], double r[9]);          /* w, x, y, z */
void net_rot_from_euler(double phi, double theta, double psi, double r[9]);
void net_rot_to_euler(const double r[9], double *phi, double *theta, double *psi);
double net_rot_angle_between(const double a[9], const double b[9]); /* rad */

/* ------------------------------------------------------------------------
 * Dead reckoning
 * ---------------------------------------------------------------------- */

/* An entity's state at t0 as its receivers extrapolate it, in one frame
 * (world or ECEF: the map between them is affine, so linear extrapolation
 * is the same in both). */
typedef struct net_dr {
    int algorithm;   /* NET_DRM_*; body-axis forms 6..9 as their world forms */
    double t0;       /* s */
    double pos[3];   /* m */
    double vel[3];   /* m/s */
    double acc[3];   /* m/s^2 (FPW/RPW/RVW ignore it) */
    double rot[9];   /* body -> frame */
    double w[3];     /* body-axis angular velocity, rad/s */
} net_dr;

/* Position and attitude at time t (attitude rotated by the body rates for
 * the R algorithms, held for the F ones). */
void net_dr_at(const net_dr *d, double t, double pos[3], double rot[9]);
/* True when the receivers' extrapolation of `d` at t is more than the
 * thresholds from the truth (pos, rot), or the heartbeat is due. */
bool net_dr_needs_update(const net_dr *d, double t, const double pos[3], const double rot[9],
                         double last_sent_t);

/* ------------------------------------------------------------------------
 * The link
 * ---------------------------------------------------------------------- */

#define NET_MAX_REMOTES 256
#define NET_MAX_LOCAL 4096

typedef struct net_def {
    const char *host;    /* destination: unicast, broadcast or a multicast group */
    int port;            /* destination port, and the port listened on */
    int listen_port;     /* 0: the same as port */
    const char *iface;   /* address of the interface for multicast (default 127.0.0.1) */
    int exercise, site, app;
    net_origin origin;
    int entities;        /* vehicles published, 1 .. NET_MAX_LOCAL (entity numbers 1..N) */
    const char *marking; /* up to 11 ASCII characters (default "AUVSIM") */
    net_entity_type type;
    double mass;         /* kg, for Collision PDUs */
    double current[3];   /* the world's current, m/s (velocity over the ground = R nu + current) */
    const char *log_path;     /* pcap of every PDU sent and received, or NULL */
    const char *remotes_path; /* CSV of the remote entities seen, or NULL */
    bool receive;        /* listen for other entities (default true) */
    /* A fleet's markings: entity n's is `marking` followed by n, zero-padded
     * to NET_MARKING_DIGITS digits ("AUV" -> "AUV0001"); the caller keeps
     * marking short enough for both to fit in 11 characters. */
    bool number_markings;
    /* At most this many PDUs a second of wall time leave the link (0: no
     * cap; default NET_DEFAULT_RATE). What is over it waits in the ring;
     * when the ring is full the dynamics thread counts `queue full` and
     * offers the vehicle's state again at its next step (never waits). */
    double max_rate;
} net_def;

#define NET_MARKING_DIGITS 4
#define NET_DEFAULT_RATE 10000.0 /* PDUs/s: 1.4 MB/s of Entity State PDUs */

net_def net_default_def(void);

typedef struct net_link net_link;

/* Parse "HOST:PORT" (port 1..65535). -1 with err set. */
int net_parse_address(const char *text, char *host, size_t host_size, int *port, char *err,
                      size_t err_size);

/* Open the socket (non-blocking), the log, and start the I/O thread. NULL
 * with err set. */
net_link *net_link_create(const net_def *def, char *err, size_t err_size);
/* Leave the exercise: send what is queued, join the I/O thread, then send
 * a deactivation ESPDU for every entity published. After it, the counters
 * are final. net_link_destroy calls it when it was not called. */
void net_link_stop(net_link *l);
/* Stop, close the log (renamed into place), free. Returns 0, or -1 with err
 * set when the log could not be written. */
int net_link_destroy(net_link *l, char *err, size_t err_size);

/* Dynamics thread (the single producer): vehicle `index`'s state at sim
 * time t. Decides, deterministically from sim time alone, whether an Entity
 * State PDU is due (first state, heartbeat, thresholds) and queues it; never
 * blocks. `frozen` marks the vehicle as frozen (blown up). */
void net_link_publish(net_link *l, int index, double t, const dyn_state *s, bool frozen);
/* Dynamics thread: a contact began on vehicle `index` at world point `point`
 * with closing speed `speed` (m/s): a Collision PDU. */
void net_link_collision(net_link *l, int index, double t, const dyn_state *s,
                        const double point[3], double speed);

/* A remote entity as last heard of, in world coordinates. */
typedef struct net_remote {
    net_entity_id id;
    net_entity_type type;
    char marking[12];
    uint8_t version;
    net_dr dr;           /* world frame; t0 on the link's monotonic clock */
    double sender_t;     /* the sender's time stamp (s past the hour) of the last update */
    double heard;        /* monotonic time of the last update, s */
    uint64_t updates;
    bool frozen;
} net_remote;

typedef struct net_stats {
    uint64_t sent, received, own, ignored, remotes_dropped_full, send_errors,
        queue_full, collisions_sent, collisions_received, timed_out, deactivated;
    uint64_t bad[NET_BAD_COUNT]; /* by reason */
    uint64_t bad_total;
    uint64_t dropped_at_exit; /* queued PDUs the rate cap left unsent at the end */
} net_stats;

/* The monotonic clock the link stamps remotes with, s (any thread). */
double net_now(void);
/* One consumer thread (the render thread): the newest table of remote
 * entities (copied into out, at most max); returns the count. */
int net_link_remotes(net_link *l, net_remote *out, int max);
/* Any thread: the counters. */
net_stats net_link_stats(const net_link *l);
/* Any thread: what the link's geodesy did about the geoid (net_geo_geoid). */
net_geoid_state net_link_geoid(const net_link *l, double *n, char *why, size_t why_size);
/* The sentence a command prints (once, on stderr) when the link fell back
 * to the ellipsoid for want of the geoid grid; returns 0 and leaves buf
 * empty when the geoid was applied or not asked for. */
int net_link_geoid_warning(const net_link *l, char *buf, size_t size);
/* A one-line summary of the counters ("sent 12, received 40, bad 3 ..."). */
void net_stats_format(const net_stats *s, char *buf, size_t size);

/* ------------------------------------------------------------------------
 * pcap logs (libpcap)
 * ---------------------------------------------------------------------- */

/* Replay a pcap file's UDP payloads to host:port with their recorded
 * timing scaled by 1/speed (0: as fast as possible). Prints nothing;
 * returns the count sent, or -1 with err set. */
long net_pcap_play(const char *path, const char *host, int port, double speed, char *err,
                   size_t err_size);
/* Call fn for each UDP payload of a pcap file (t = capture time, s). -1
 * with err set. */
long net_pcap_each(const char *path,
                   void (*fn)(void *user, double t, const uint8_t *data, size_t n),
                   void *user, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_NET_H */
