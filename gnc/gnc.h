/* SPDX-License-Identifier: MIT
 * gnc.h: auvsim's guidance, navigation and control, the contract
 * (thesis chapter VIII.B; docs/autonomy.md is the design).
 *
 *   - Autopilot (VIII.B.1): sliding-mode control after Healey & Lienard
 *     (1993): steering (heading -> rudder), diving (depth and pitch -> stern
 *     planes), the bow planes on a loop of their own (depth through heave
 *     force), speed (rpm from the surge equation). Gains and sliding surfaces
 *     are derived from the vehicle's coefficients at the commanded speed
 *     (gnc_design_make). A PID autopilot beside it, selectable.
 *   - Navigator (VIII.B.2): its own position estimate, truth, dead
 *     reckoning (heading and speed through the water, plus the current when
 *     the mission says it is known), or (issue 12) a Kalman filter on the
 *     DVL with GPS fixes at the surface and terrain-aided fixes by a
 *     particle filter, on sensors with noise models. The autopilot steers on
 *     the estimate, never on the truth.
 *   - Guidance: line-of-sight path following of straight legs with integral
 *     drift compensation, depth or altitude per leg, time on top, loiter
 *     circles, surfacing.
 *   - Missions (VIII.B.3): the mission file of docs/interfaces.md, parsed
 *     with "file:line: message" errors, flown by a gnc_pilot.
 *
 * Units and frames as in dyn.h (SI, world NED with z = depth, body x
 * forward, y starboard, z down). Threads: none here, no hidden state. A
 * gnc_pilot belongs to one vehicle and is only touched by whoever steps that
 * vehicle (the engine's fleet step calls gnc_pilot_control from any thread,
 * one vehicle per call), so fleets stay bit-identical at any worker count.
 */
#ifndef AUVSIM_GNC_H
#define AUVSIM_GNC_H

#include "dyn.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gnc_error {
    char msg[512];
} gnc_error;

/* ------------------------------------------------------------------------
 * Autopilot design: linear models of the vehicle at speed U and the gains
 * ---------------------------------------------------------------------- */

typedef enum gnc_law {
    GNC_LAW_SMC, /* sliding mode (Healey & Lienard 1993) */
    GNC_LAW_PID, /* PID, gains by pole placement on the same models */
    GNC_LAW_COUNT
} gnc_law;
const char *gnc_law_name(gnc_law law);  /* "smc", "pid" */
gnc_law gnc_law_find(const char *name); /* GNC_LAW_COUNT when unknown */

/* One single-input sliding-mode loop on a three-state linear model
 * x_dot = A x + b u: gains k (pole placement, one pole at zero), the sliding
 * surface sigma = s . (x - x_ref) (s the left eigenvector of A - b k' for
 * the zero pole, scaled to s . b = 1), the reaching gain eta and the
 * boundary layer phi: u = -k . (x - x_ref) - eta sat(sigma / phi). */
typedef struct gnc_smc_loop {
    double A[3][3], b[3];
    double poles[3]; /* closed-loop poles placed: 0, -p1, -p2 (1/s) */
    double k[3], s[3];
    double eta, phi;
} gnc_smc_loop;

typedef struct gnc_design {
    double U;     /* the speed it was designed for, m/s */
    double u_max; /* the steady speed at RPM_MAX, m/s */
    /* Steering, states (v, r, psi); diving, states (q, theta, z). */
    gnc_smc_loop steer, dive;
    /* The largest heading and depth errors the surfaces are given, so that
     * a large step commands a turn rate of r_max and a pitch of theta_max
     * instead of saturating the fins into a limit cycle. */
    double r_max, psi_err_max;   /* rad/s, rad */
    double theta_max, z_err_max; /* rad, m */
    /* Bow planes: sigma_b = (z_dot - z_dot_ref) on the heave equation
     * m33 w_dot = Zw w + Zb db, z_dot_ref = lambda_b (z_ref - z) clamped to
     * +- zdot_max. */
    double heave_m, heave_zw, heave_zb; /* kg, N s/m, N/rad (both planes) */
    double bow_lambda, bow_eta, bow_phi, zdot_max;
    /* Speed: the surge equation m11 u_dot = X(u, n) solved for n. */
    double surge_m, speed_eta, speed_phi;
    /* PID: heading (Nomoto K, T of the steering model), depth through a
     * pitch loop (PD on the pitch model) fed by a depth PI. */
    double nomoto_K, nomoto_T;
    double turn_kappa; /* v / r in a steady turn */
    double pid_h_kp, pid_h_ki, pid_h_kd; /* rudder = (kp e + ki int e - kd r) / K */
    double pid_th_k, pid_q_k;            /* stern = kth (th - th_ref) + kq q */
    double pid_z_kp, pid_z_ki;           /* th_ref = -(kp ez + ki int ez) */
} gnc_design;

/* Derive the design for vehicle v at speed U (m/s, >= 0.3). Returns 0, or
 * -1 with err set when the vehicle's coefficients give an uncontrollable
 * model (no rudder or stern-plane authority) or the poles cannot be placed. */
int gnc_design_make(const dyn_vehicle *v, double U, gnc_design *d, gnc_error *err);

/* Propeller rpm for steady speed u (the surge trim eta = 1). */
double gnc_trim_rpm(double u);

/* ------------------------------------------------------------------------
 * Measurements and the navigator
 * ---------------------------------------------------------------------- */

/* What the vehicle's sensors give the navigator and the autopilot: exact
 * (gnc_sense, `sensors perfect`) or noisy (gnc_sensors_sample). */
typedef struct gnc_meas {
    double phi, theta, psi; /* attitude (compass, inclinometers), rad */
    double nu[6];           /* velocity through the water (u v w, p q r) */
    double depth;           /* pressure depth, m */
    int has_altitude;       /* the altimeter sees a floor */
    double altitude;        /* m above the floor under the vehicle */
    double R[3][3];         /* body -> world rotation of the attitude */
    /* Issue 12's sensors (gnc_sensors_sample; exact in `sensors perfect`). */
    double t;               /* mission time of the measurement, s */
    unsigned fresh;         /* bit (1u << gnc_sensor_id): a new sample came this update */
    int dvl_bottom;         /* the DVL has bottom lock: dvl_ground is valid */
    double dvl_ground[3];   /* DVL bottom track: velocity over the ground, body axes, m/s */
    double dvl_water[3];    /* DVL water track: velocity through the water, body axes, m/s */
    double dvl_beam[4];     /* slant ranges of the four beams (fwd, aft, port, stbd), m; 0 none */
    double alt_range;       /* the altimeter's slant range along body z, m (0: none) */
    int gps_valid;          /* a GPS position (the antenna is out of the water) */
    double gps[2];          /* GPS position x (north), y (east), m */
} gnc_meas;

/* Exact measurements of the true state s in env (the floor by env->floor,
 * or the pool's): attitude, rates, water speeds, depth, altitude. */
void gnc_sense(const dyn_state *s, const dyn_env *env, gnc_meas *m);
/* The same with the floor the step already sampled under the vehicle
 * (dyn_forces.floor of the step that returned s, may be NULL): the
 * altimeter reads it instead of querying the floor again (dyn_floor_under;
 * the same bits either way). */
void gnc_sense_known(const dyn_state *s, const dyn_env *env, const dyn_floor_sample *known,
                     gnc_meas *m);

/* ------------------------------------------------------------------------
 * Sensors with noise (issue 12; gnc_sensors.c, docs/autonomy.md "Sensors")
 * ---------------------------------------------------------------------- */

/* A pilot's random numbers: xoshiro256** (Blackman & Vigna) seeded through
 * splitmix64 from (seed, stream); each sensor has its own stream, so that a
 * run is the same bits whatever the thread count and whatever else draws. */
typedef struct gnc_rng {
    uint64_t s[4];
    double spare; /* Box-Muller's second value */
    int has_spare;
} gnc_rng;
void gnc_rng_seed(gnc_rng *r, uint64_t seed, uint64_t stream);
uint64_t gnc_rng_next(gnc_rng *r);
double gnc_rng_uniform(gnc_rng *r); /* [0, 1) */
double gnc_rng_normal(gnc_rng *r);  /* N(0, 1) (Box-Muller, both values used) */

typedef enum gnc_sensor_id {
    GNC_SENSOR_DEPTH,     /* pressure depth, m */
    GNC_SENSOR_COMPASS,   /* heading, rad */
    GNC_SENSOR_ATTITUDE,  /* roll and pitch (inclinometers), rad */
    GNC_SENSOR_GYRO,      /* body rates p q r, rad/s */
    GNC_SENSOR_DVL,       /* velocity (bottom and water track), m/s; beam ranges */
    GNC_SENSOR_ALTIMETER, /* slant range along body z, m */
    GNC_SENSOR_GPS,       /* horizontal position at the surface, m */
    GNC_SENSOR_COUNT
} gnc_sensor_id;
const char *gnc_sensor_name(gnc_sensor_id id); /* "depth", "compass", ... */
gnc_sensor_id gnc_sensor_find(const char *name); /* GNC_SENSOR_COUNT when unknown */

/* One sensor's error model (SI: m, rad, m/s, rad/s). A sample at time t is
 *   y = x + b(t) + white N(0,1)          (range sensors: + scale x N(0,1))
 *   b(0) = bias N(0,1) (a turn-on bias drawn per run),
 *   b(t2) = b(t1) + walk sqrt(t2 - t1) N(0,1)  (a random walk),
 * taken every 1/rate s and lost with probability dropout (the last good
 * sample then holds and no fresh bit is set). */
typedef struct gnc_noise_model {
    double bias;    /* 1-sigma of the turn-on bias */
    double white;   /* 1-sigma of the white noise of a sample */
    double walk;    /* the bias's random walk, units / sqrt(s) */
    double dropout; /* probability that a sample is lost, 0..1 */
    double rate;    /* samples per second, Hz */
    double range;   /* dvl, altimeter: the farthest floor seen, m; gps: the deepest the antenna works, m */
    double scale;   /* dvl, altimeter: white noise proportional to the value (fraction) */
    double water;   /* dvl: the white noise of water track, m/s */
} gnc_noise_model;

typedef struct gnc_sensor_config {
    int perfect; /* 1: exact measurements (the default: `sensors perfect`) */
    gnc_noise_model m[GNC_SENSOR_COUNT];
} gnc_sensor_config;
/* The stated default models (docs/autonomy.md); perfect = 1. */
void gnc_sensor_defaults(gnc_sensor_config *c);

typedef struct gnc_sensor_state {
    gnc_rng rng;
    double bias[3];  /* the bias now, per axis */
    double t_last;   /* when the last sample was due, s (< 0 before the first) */
    long samples, dropped;
} gnc_sensor_state;

typedef struct gnc_sensors {
    gnc_sensor_config cfg;
    gnc_sensor_state s[GNC_SENSOR_COUNT];
    gnc_meas held; /* the last good samples */
    int started;
    /* The floor sample of the vehicle's last step (the pilot's floor_known),
     * NULL: the altimeter's exact value queries the floor itself. */
    const dyn_floor_sample *floor_known;
} gnc_sensors;

/* Seed the sensors of vehicle `vehicle` from the run's seed. */
void gnc_sensors_init(gnc_sensors *z, const gnc_sensor_config *c, uint64_t seed, int vehicle);
/* The measurement at mission time t of the true state s in env (the true
 * current from env at env time t_env): samples due are taken (noisy, or exact
 * when cfg.perfect), the rest hold. */
void gnc_sensors_sample(gnc_sensors *z, double t, double t_env, const dyn_state *s,
                        const dyn_env *env, gnc_meas *m);
/* The slant range from pos along unit direction d (world) to env's floor,
 * within max_range; 0 when none. The footprint by fixed-point iteration
 * from the guess r0 (0: straight below): it converges where the floor's
 * slope along the beam is less than the beam's, to 5 mm or `iterations`. */
double gnc_floor_range(const dyn_env *env, const double pos[3], const double d[3],
                       double max_range, double r0, int iterations);

typedef enum gnc_nav_mode {
    GNC_NAV_DEAD_RECKONING, /* heading and speed through the water (+ known current) */
    GNC_NAV_TRUTH,          /* the true position (a perfect navigator) */
    GNC_NAV_DVL,            /* Kalman filter: DVL bottom / water track, current, GPS */
    GNC_NAV_TAN,            /* the DVL filter with terrain-aided fixes (particle filter) */
    GNC_NAV_COUNT
} gnc_nav_mode;
const char *gnc_nav_mode_name(gnc_nav_mode m); /* "dead-reckoning", "truth", "dvl", "tan" */
gnc_nav_mode gnc_nav_mode_find(const char *name);

/* The navigator's estimate. */
typedef struct gnc_nav {
    gnc_nav_mode mode;
    double pos[3];       /* estimated world position, m */
    double var_xy;       /* variance of each horizontal coordinate, m^2 */
    double current[3];   /* the current it assumes (the known one, else 0) */
    double vel_prev[3];  /* last world velocity (trapezoidal dead reckoning) */
    double drift_rate;   /* variance growth per metre run, m^2 / m */
    int started;
    /* dvl and tan (gnc_navfilter.c): the Kalman filter's state X = (x, y,
     * current north, current east, compass bias) and covariance P. */
    double X[5], P[5][5];
    double start[3];     /* the known start it began from (gnc_nav_init) */
    double q_current;    /* the current's random walk the filter assumes, (m/s)^2 / s */
    const gnc_sensor_config *sens; /* the models the filter is tuned to */
    double sigma_xy[2];  /* 1-sigma of x and y of the estimate given out, m */
    double t_last;       /* the last update's time, s */
    long gps_fixes, tan_fixes;
    /* tan: divergence (docs/autonomy.md, "Divergence"): the count of
     * losses detected and of recoveries, and one pending for the pilot's
     * event (cleared by it), with what was seen. */
    long tan_divergences, tan_recoveries;
    int tan_event;          /* 1: nav_diverged pending, 2: nav_recovered pending */
    double tan_event_chi2;  /* the best particle's normalised range residual, per range */
    double tan_event_sigma; /* the re-spread cloud's 1-sigma, or the recovered sigma, m */
    struct gnc_tan *tan; /* tan: the particle filter (allocated by gnc_nav_filter_init) */
} gnc_nav;

/* The navigation settings of a mission (`navigation` keys). */
typedef struct gnc_nav_config {
    double current_sigma;  /* prior 1-sigma of each current component, m/s */
    double current_walk;   /* the current's random walk, m/s / sqrt(s) */
    double init_sigma;     /* prior 1-sigma of the start position, m */
    int particles;         /* tan: particle count */
    double tan_interval;   /* tan: seconds between terrain updates */
    double map_sigma;      /* tan: the chart's depth error, m */
    double init_offset[2]; /* the estimate's start off the true start (init_dx, init_dy), m */
} gnc_nav_config;
void gnc_nav_config_defaults(gnc_nav_config *c);

/* dvl and tan: start the filter (after gnc_nav_init) with its models; 0, or
 * -1 when the particles cannot be allocated. The particles draw from rng
 * (the pilot's, seeded by the run's seed). */
int gnc_nav_filter_init(gnc_nav *n, const gnc_nav_config *c, const gnc_sensor_config *sens,
                        uint64_t seed, int vehicle);
/* One update of the filter at the measurement's time (m->t) in env (its
 * floor is the chart the terrain updates match against). */
void gnc_nav_filter_update(gnc_nav *n, const gnc_meas *m, const dyn_env *env);
/* tan: the particle cloud, for drawing (x, y world m; w weights summing to
 * 1); returns the count, 0 (and NULLs) without a particle filter. The
 * arrays belong to n and change at its next update. */
int gnc_nav_particles(const gnc_nav *n, const double **x, const double **y, const double **w);
void gnc_nav_free(gnc_nav *n);

/* Start at the known initial position pos (the mission's start). */
void gnc_nav_init(gnc_nav *n, gnc_nav_mode mode, const double pos[3], const double current[3]);
/* Advance the estimate by dt from a measurement; truth (the true position)
 * is used only in GNC_NAV_TRUTH mode. */
void gnc_nav_predict(gnc_nav *n, const gnc_meas *m, const double truth[3], double dt);
/* Fuse a horizontal position fix (x, y) with standard deviation sigma (m):
 * the scalar Kalman update of each coordinate. The depth is always the
 * pressure depth. */
void gnc_nav_fix(gnc_nav *n, double x, double y, double sigma);

/* ------------------------------------------------------------------------
 * The autopilot
 * ---------------------------------------------------------------------- */

/* What the autopilot is asked to hold. */
typedef struct gnc_ref {
    double psi;   /* heading, rad */
    double z;     /* depth, m */
    double u;     /* speed through the water, m/s */
    double r;     /* turn rate the heading reference moves at (feedforward), rad/s */
    double theta_max; /* the pitch it may use for depth changes (0: the design's) */
    int stop;     /* 1: propeller stopped, fins centred */
} gnc_ref;

typedef struct gnc_autopilot {
    gnc_law law;
    gnc_design d;
    int designed;
    double int_psi, int_z; /* PID integrals (anti-windup by clamping and conditional integration) */
    double sigma_steer, sigma_dive, sigma_bow, sigma_speed; /* last surfaces, for display */
    const dyn_vehicle *v;
    int stern_out; /* issue 12: the stern planes are held by a fault: the bow planes take
                      depth on their own (docs/autonomy.md, "Faults") */
} gnc_autopilot;

/* 0, or -1 with err (the design at U0 failed). */
int gnc_autopilot_init(gnc_autopilot *a, const dyn_vehicle *v, gnc_law law, double U0,
                       gnc_error *err);
/* One update: commands for the fins and the propeller from the measurement
 * (attitude, rates, speeds, depth) and the reference; dt is the update
 * period. Redesigns when the speed reference moves by more than 0.05 m/s. */
void gnc_autopilot_update(gnc_autopilot *a, const gnc_meas *m, const gnc_ref *ref, double dt,
                          dyn_command *cmd);

/* ------------------------------------------------------------------------
 * Mission factors (issue 12; gnc_factors.c, gnc_sonar.c, gnc_replan.c;
 * docs/autonomy.md "Obstacles, sonar, faults, replanner"): unplanned
 * obstacles, the forward-looking sonar, faults and the replanner.
 * ---------------------------------------------------------------------- */

/* A current that changes in time, with depth and with position (issue 12;
 * gnc_current.c, the mission's current_* items):
 *   c(t, x, y, z) = s(z) [ base(t) + sum tides(t) + sum jets(x, y, t) ] (+ w down)
 * base(t): the `current` line at t = 0 and the `current_at` keyframes,
 * linear in between, held after the last; a tide: amplitude A along a
 * direction, A sin(2 pi t / period + phase); a jet: speed exp(-(d/width)^2)
 * along a line through (x, y) (d the distance from it; a canyon's axis),
 * tidal when it has a period; s(z): the `current_depth` profile, linear in
 * depth between its points, held beyond (1 without points). */
#define GNC_CURRENT_MAX 16
typedef struct gnc_current_field {
    int active;      /* anything beyond the constant `current`: the world flies the field */
    int nkeys;
    double key_t[GNC_CURRENT_MAX], key_v[GNC_CURRENT_MAX][3];
    int key_known[GNC_CURRENT_MAX];
    int nlayers;
    double layer_z[GNC_CURRENT_MAX], layer_s[GNC_CURRENT_MAX];
    int layers_known;
    int ntides;
    struct gnc_tide {
        double a[2], period, phase;
        int known;
    } tide[GNC_CURRENT_MAX];
    int njets;
    struct gnc_jet {
        double x, y, dir[2], width, speed, period, phase;
        int known;
    } jet[GNC_CURRENT_MAX];
    double base[3];  /* the `current` line */
    int base_known;
} gnc_current_field;
/* The field's current at (t, pos); known_only: only the parts the mission
 * tells the navigator of (known=1; the depth profile counts when known). */
void gnc_current_eval(const gnc_current_field *f, double t, const double pos[3], int known_only,
                      double out[3]);
/* dyn_current_fn for env->current_fn (ctx: a gnc_current_field). */
void gnc_current_fn(void *ctx, double t, const double pos[3], double out[3]);

#define GNC_MAX_OBSTACLES 64
#define GNC_SONAR_MAX_BEAMS 128
#define GNC_MAX_FAULTS 16
#define GNC_MAX_LIVE_FAULTS 16 /* struck during the flight (the window's fault keys) */
#define GNC_MAX_DETOUR 3
#define GNC_SEEN_MAX 96

/* The forward-looking sonar: beams x rows rays spread evenly over a fan
 * `width` wide (azimuth, about the bow) and `height` high (elevation,
 * about `tilt` down), from the bow. A return is the first hit within
 * `range` of the floor (env->floor), the pool's walls and floor, or an
 * obstacle; its range has Gaussian noise of sigma noise + noise_frac x
 * range (seeded: the same seed gives the same returns). */
typedef struct gnc_sonar_config {
    int enabled;
    int beams, rows;
    double width, height, tilt; /* rad: full fan angles, the fan's depression */
    double range;               /* m */
    double rate_hz;             /* scans per second (at most the pilot's rate) */
    double noise, noise_frac;   /* m, fraction of the range */
} gnc_sonar_config;

typedef struct gnc_sonar_return {
    int hit;          /* 0: nothing within range on this beam */
    double range;     /* measured, m */
    double bearing;   /* beam azimuth from the bow, rad, + to starboard */
    double elevation; /* beam elevation, rad, + up */
    double point[3];  /* the return placed by the navigator's estimate (world m) */
    int source;       /* what it truly hit (display and tests only; the pilot never reads
                         it): -2 none, -1 floor or pool, else the obstacle index */
} gnc_sonar_return;

typedef struct gnc_sonar {
    gnc_sonar_config cfg;
    long scans;          /* scans made */
    double t;            /* mission time of the last scan, s */
    int count;           /* beams of the last scan (beams x rows) */
    int nearest;         /* index of the nearest return, -1 none */
    gnc_sonar_return r[GNC_SONAR_MAX_BEAMS];
} gnc_sonar;

typedef enum gnc_fault_kind {
    GNC_FAULT_RUDDER_JAM, /* the rudder held at `angle` */
    GNC_FAULT_STERN_JAM,  /* the stern planes held at `angle` */
    GNC_FAULT_BOW_JAM,    /* both bow planes held at `angle` */
    GNC_FAULT_RUDDER_LOST, /* the fin gone: no force (as a fin at 0) */
    GNC_FAULT_STERN_LOST,
    GNC_FAULT_BOW_LOST,
    GNC_FAULT_PROP_LOST,  /* the propeller stops */
    GNC_FAULT_PROP_LIMIT, /* at most `fraction` of RPM_MAX */
    GNC_FAULT_DEPTH_DROPOUT,     /* the pressure gauge gives nothing */
    GNC_FAULT_DEPTH_DRIFT,       /* its bias grows by `rate` m/s */
    GNC_FAULT_COMPASS_DROPOUT,   /* the compass gives nothing */
    GNC_FAULT_COMPASS_DRIFT,     /* its heading bias grows by `rate` deg/s */
    GNC_FAULT_ALTIMETER_DROPOUT, /* no altitude */
    GNC_FAULT_SONAR_DROPOUT,     /* no returns */
    GNC_FAULT_KIND_COUNT
} gnc_fault_kind;
const char *gnc_fault_kind_name(gnc_fault_kind k); /* "stern_jam", ... */
gnc_fault_kind gnc_fault_kind_find(const char *name);

/* When a fault strikes: at mission time `value` (GNC_COND_TIME, `at=`), or
 * when a true quantity first passes it (`when=depth>30`). */
typedef enum gnc_cond_var {
    GNC_COND_TIME, GNC_COND_DEPTH, GNC_COND_ALTITUDE, GNC_COND_X, GNC_COND_Y, GNC_COND_SPEED,
    GNC_COND_COUNT
} gnc_cond_var;

typedef struct gnc_fault {
    int kind;           /* gnc_fault_kind */
    int line;           /* the mission line */
    int cond_var;       /* gnc_cond_var */
    int cond_above;     /* 1: var > value, 0: var < value (time: always >=) */
    double cond_value;
    double value;       /* jam angle (rad), prop fraction, drift rate (m/s or rad/s) */
} gnc_fault;

/* The sensor faults in force, as the sensor models apply them: a dropout
 * bit per sensor and the drifting biases. */
enum { GNC_DROP_DEPTH = 1, GNC_DROP_COMPASS = 2, GNC_DROP_ALTIMETER = 4,
       GNC_DROP_SONAR = 8 };
typedef struct gnc_sensor_faults {
    unsigned dropout;    /* GNC_DROP_* bits */
    double depth_bias;   /* m, added to the pressure depth */
    double heading_bias; /* rad, added to the compass */
} gnc_sensor_faults;

typedef enum gnc_emergency {
    GNC_EMERGENCY_SURFACE, /* surface where it is (default) */
    GNC_EMERGENCY_RETURN,  /* fly back to the start at the depth in force, then surface */
    GNC_EMERGENCY_COUNT
} gnc_emergency;

/* What a mission file says about them (parsed by gnc_factors_item). */
typedef struct gnc_mission_factors {
    dyn_obstacle obstacles[GNC_MAX_OBSTACLES];
    int obstacle_lines[GNC_MAX_OBSTACLES];
    int obstacle_count;
    gnc_sonar_config sonar;
    int avoid;          /* the replanner detours around sonar returns on the path */
    double clearance;   /* m, the detour's distance from what was seen */
    gnc_fault faults[GNC_MAX_FAULTS];
    int fault_count;
    gnc_emergency emergency;
    int emergency_line;
} gnc_mission_factors;

/* A mission line that may be one of the factors' items (obstacle, sonar,
 * avoid, fault, emergency): returns 1 when it is not (the caller goes on),
 * 0 when it was taken, -1 with err "path:line: message". keys[0] is the
 * item; vals[i] is NULL for a bare word. */
int gnc_factors_item(gnc_mission_factors *f, const char *path, int line, int n,
                     char *const *keys, char *const *vals, gnc_error *err);
/* An obstacle file (`mission run --obstacles F`): `obstacle` lines as in a
 * mission, `#` comments, blank lines; appended to f's obstacles. 0, or -1
 * with err "path:line: message". */
int gnc_obstacles_load(const char *path, gnc_mission_factors *f, gnc_error *err);
/* The defaults (sonar on, avoid on, clearance 10 m, emergency surface). */
void gnc_factors_defaults(gnc_mission_factors *f);


typedef enum gnc_step_kind {
    GNC_STEP_GOTO,
    GNC_STEP_LOITER,
    GNC_STEP_SURFACE,
    GNC_STEP_FIX, /* issue 12's gps_fix: rise, take GPS fixes for `seconds` at the surface, go on */
} gnc_step_kind;

/* One flown step: a mission item after expansion (a survey becomes its
 * gotos; speed, radius and limits are folded into each step). */
typedef struct gnc_step {
    gnc_step_kind kind;
    int line;              /* the item's 1-based line in the file */
    double x0, y0, x1, y1; /* goto: the leg, from the previous point; loiter: centre x1, y1 */
    int altitude_mode;     /* 1: hold `alt` above the floor, else depth z */
    double z, alt;
    double speed;          /* m/s through the water */
    double time;           /* time on top, s from the start; < 0 none */
    double radius;         /* acceptance radius, m */
    double seconds, loiter_radius; /* loiter; gps_fix: seconds at the surface */
    double min_altitude, max_depth, max_time; /* limits in force (< 0: none) */
} gnc_step;

typedef struct gnc_mission {
    char name[128];
    char path[256];
    dyn_state start;
    dyn_command start_cmd;
    double current[3];      /* the world's current, m/s */
    int current_known;      /* the navigator is told it */
    gnc_nav_mode nav;       /* auvsim: `navigation` item (default dead reckoning) */
    gnc_law law;            /* auvsim: `autopilot` item (default smc) */
    gnc_step *steps;
    int step_count, step_capacity;
    double planned_s;       /* a rough mission length (legs at their speeds), s */
    gnc_mission_factors fx; /* obstacles, sonar, faults, replanner (issue 12) */
    /* Issue 12's navigation items (gnc_navmission.c): */
    gnc_sensor_config sensors;  /* `sensors`, `sensor` (default perfect) */
    int sensor_lines;           /* the first `sensor` line (0: none) */
    int sensors_line;           /* the `sensors` line (0: none) */
    gnc_nav_config navcfg;      /* `navigation MODE key=...` */
    gnc_current_field field;    /* `current_at`, `current_depth`, `current_tide`, `current_jet` */
} gnc_mission;

/* The navigation items of a mission (sensors, sensor, navigation,
 * current_at, current_depth, current_tide, current_jet): 1 when words[0]
 * is one of them and was parsed, 0 when it is not one of them, -1 with err
 * "path:line: message". vals[i] is NULL for a bare word. */
int gnc_mission_nav_item(gnc_mission *m, const char *path, int line, int n, char **keys,
                         char **vals, gnc_error *err);
/* After the whole file: the checks across lines; 0 or -1 with err. */
int gnc_mission_nav_finish(gnc_mission *m, const char *path, gnc_error *err);

/* Parse a mission; 0, or -1 with err "path:line: message". */
int gnc_mission_parse(const char *text, size_t len, const char *path, gnc_mission *m,
                      gnc_error *err);
int gnc_mission_load(const char *path, gnc_mission *m, gnc_error *err);
void gnc_mission_free(gnc_mission *m);

/* ------------------------------------------------------------------------
 * The pilot: one vehicle flying one mission
 * ---------------------------------------------------------------------- */

typedef enum gnc_phase {
    GNC_PHASE_RUNNING,
    GNC_PHASE_ABORTING, /* a limit tripped: surfacing */
    GNC_PHASE_DONE,     /* the mission completed (or the aborted vehicle is up) */
} gnc_phase;

typedef struct gnc_event {
    double t;
    char kind[24]; /* leg_begun, waypoint_reached, time_on_top, limit_tripped, abort, surfaced, done */
    int leg;       /* the item's line */
    char detail[160];
} gnc_event;

#define GNC_EVENT_QUEUE 32

/* The pilot's side of the mission factors: the sonar's last scan, the
 * faults in force, the replanner's detour. Public so that the window can
 * draw them. */
typedef struct gnc_pilot_factors {
    gnc_sonar sonar;
    uint64_t seed;
    /* The mission's faults, then those struck live (a key in the window,
     * gnc_pilot_strike_fault): index fault_count + i is live[i]. */
    unsigned char fault_on[GNC_MAX_FAULTS + GNC_MAX_LIVE_FAULTS];
    double fault_t[GNC_MAX_FAULTS + GNC_MAX_LIVE_FAULTS];
    gnc_fault live[GNC_MAX_LIVE_FAULTS];
    int live_count;
    gnc_sensor_faults sensor;
    unsigned jammed;            /* bit per dyn_actuator held by a fault */
    double jam[DYN_ACT_COUNT];  /* the value it is held at (rad, rpm) */
    double rpm_limit;           /* rpm, the propeller's limit in force */
    double held_depth, held_psi; /* dead-reckoned depth and heading while a gauge is out */
    int emergency;              /* 1: a fault the vehicle cannot fly through struck */
    double u_fault;             /* m/s, the most speed a fault leaves the vehicle (0: none) */
    double diverge_s;           /* s the depth error has grown since a fin fault */
    double last_ez;
    double stuck_s, stuck_z;    /* surfacing on the bow planes: s since it last rose, depth then */
    /* The detour: legs flown before the current step resumes. */
    int detour_count, detour_idx;
    gnc_step detour[GNC_MAX_DETOUR];
    int replans, step_replans;
    int detour_side;            /* -1 port, +1 starboard: the side a detour passes on */
    /* What the sonar has seen in the way (uncharted returns in the path's
     * depth band), the last GNC_SEEN_MAX of them, until the leg is done. */
    double seen[GNC_SEEN_MAX][3];
    int seen_count, seen_next;
    int returning;              /* emergency return: flying `ret` before surfacing */
    gnc_step ret;
    long contacts;              /* obstacle contacts reported (gnc_pilot_contact) */
} gnc_pilot_factors;

typedef struct gnc_pilot {
    const gnc_mission *m;
    const dyn_vehicle *v;
    const dyn_env *env;
    gnc_nav nav;
    gnc_autopilot ap;
    gnc_meas meas;
    double rate_hz;      /* updates per second */
    uint64_t every;      /* steps per update */
    uint64_t n0;         /* the step of the first call: mission time is (n - n0) dt */
    double dt;           /* the physics step, s */
    gnc_phase phase;
    int aborted;         /* 1: the mission was aborted */
    int manual;          /* 1: the pilot has taken over (commands left alone) */
    int step;            /* index into m->steps; -1 before the first */
    double t_step;       /* when the current step began, s */
    double ilos_int;     /* integral state of the line-of-sight law, m */
    double lookahead;    /* line-of-sight look-ahead distance, m */
    double ilos_gain;    /* integral gain, 1/s */
    int tot_warned;      /* the time-on-top event of this step was logged */
    gnc_ref ref;         /* the references in force */
    double xte_est;      /* cross-track error of the estimate, m */
    double along_left;   /* distance to the waypoint along the leg (estimate), m */
    double line[4];      /* the line the xte is measured from (x0 y0 x1 y1) */
    int have_line;
    double theta_surface;
    char abort_reason[200];
    gnc_event events[GNC_EVENT_QUEUE];
    int event_count;
    long events_dropped;
    long updates;
    gnc_pilot_factors fx; /* issue 12: sonar, faults, replans */
    /* The floor sample of the vehicle's last step (&dyn_forces.floor in its
     * fleet's forces), NULL: the altimeter queries the floor itself. */
    const dyn_floor_sample *floor_known;
    gnc_sensors sensors; /* issue 12: the vehicle's sensors (seeded by gnc_pilot_seed) */
    double fix_since;    /* gps_fix: when the surface was reached (< 0: not yet) */
    long fix_count0;     /* gps_fix: the navigator's GPS fixes when the item began */
} gnc_pilot;

/* Seed the pilot's sensors and navigation filter from the run's seed and
 * the vehicle's index (before the first gnc_pilot_control; gnc_pilot_init
 * seeds with 0, 0). 0, or -1 with err when the filter cannot be allocated. */
int gnc_pilot_seed(gnc_pilot *p, uint64_t seed, int vehicle, gnc_error *err);
/* Free what the pilot allocated (the particle filter); safe on any
 * initialised pilot, and twice. */
void gnc_pilot_free(gnc_pilot *p);

/* Prepare to fly m with vehicle v in env (both read-only and outliving the
 * pilot; env NULL only validates m against v, for `mission check` without a
 * world: such a pilot must not fly), stepping at dt, updating at rate_hz (10 when 0); law overrides the
 * mission's when < GNC_LAW_COUNT. 0, or -1 with err. */
int gnc_pilot_init(gnc_pilot *p, const gnc_mission *m, const dyn_vehicle *v,
                   const dyn_env *env, double dt, double rate_hz, int law, gnc_error *err);
/* Call at the start of every physics step n with the true state (the
 * mission's time counts from the first call's n): on every `every`-th step the navigator, guidance and autopilot run and cmd is
 * rewritten; between updates cmd holds (a zero-order hold). Pure in (p, s):
 * the engine's fleet step calls it from its worker threads. */
void gnc_pilot_control(gnc_pilot *p, uint64_t n, const dyn_state *s, dyn_command *cmd);

/* What the CSV writes for the true state s: the columns of interfaces.md
 * after those of `run`. */
typedef struct gnc_report {
    int leg;
    double psi_ref, z_ref, u_ref;
    double xte;       /* true cross-track error from the current leg's line */
    double nav[3];
    int has_altitude;
    double altitude;  /* true altitude above the floor */
    /* Issue 12 (the CSV's extra columns): */
    double nav_sigma[2];  /* the navigator's 1-sigma in x and y, m */
    double nav_current[2]; /* the current the navigator assumes or estimates, m/s */
    double current[3];    /* the true current at the vehicle, m/s */
    gnc_meas meas;        /* the last measurement */
} gnc_report;
void gnc_pilot_report(const gnc_pilot *p, const dyn_state *s, gnc_report *r);

/* The signed cross-track error of point (x, y) from the line (x0, y0) ->
 * (x1, y1), positive to starboard of its direction, and the distance still
 * to go along it (negative past the end). */
double gnc_cross_track(double x0, double y0, double x1, double y1, double x, double y,
                       double *along_left);

/* The pilot takes over (manual 1: the autopilot leaves the commands alone;
 * the navigator, the guidance and the limits go on, so the panel shows
 * what the autopilot would ask, while the line-of-sight integral is held)
 * or hands back (0: the autopilot flies again from its next update, on the
 * step in force, from the state the vehicle is in; the PID integrals start
 * from zero, so a windup learnt before the take-over does not kick the
 * fins). Called between steps, before step n; logs a take_over or a
 * hand_back event. A repeat of the mode in force does nothing. */
void gnc_pilot_set_manual(gnc_pilot *p, uint64_t n, int manual);

/* The seed of the mission's random factors (the sonar's noise): the same
 * seed, the same run. Call after gnc_pilot_init. */
void gnc_pilot_set_seed(gnc_pilot *p, uint64_t seed);

/* Tell the pilot of a contact with obstacle `obstacle` begun at time t
 * (the program's contact check after a step): it becomes a `collision`
 * event. */
void gnc_pilot_contact(gnc_pilot *p, double t, int obstacle, double speed, double depth);

/* A fault struck during the flight (the window's fault keys): as a
 * mission `fault` item with at=t (kind a gnc_fault_kind, value as
 * gnc_fault.value), struck at the pilot's next update, with its event and
 * the pilot's reaction. 0, or -1 (a bad kind or value, or more than
 * GNC_MAX_LIVE_FAULTS). */
int gnc_pilot_strike_fault(gnc_pilot *p, double t, int kind, double value);

/* The contact check that calls it (gnc_contacts.c): the state's contacts
 * with env's obstacles; each one begun (after a second clear of it) is
 * told to the pilot. `mission run` makes it after every step, the window
 * at the start of every step (the same state). Returns the deepest
 * obstacle penetration now (m, 0 when none). */
typedef struct gnc_contact_watch {
    unsigned long long touched; /* bit per obstacle (the first 64) in contact */
    double last_touch[64];      /* s, when each was last touched */
} gnc_contact_watch;
void gnc_contact_watch_init(gnc_contact_watch *w);
double gnc_contact_watch_step(gnc_contact_watch *w, gnc_pilot *p, const dyn_vehicle *v,
                              const dyn_state *s, const dyn_env *env, double t);

/* One sonar scan from the true state s (what gnc_pilot_control runs at
 * the sonar's rate; exposed for tests and the bench). */
void gnc_sonar_scan(gnc_sonar *so, const dyn_vehicle *v, const dyn_state *s,
                    const dyn_env *env, const gnc_nav *nav, const gnc_meas *m, uint64_t seed,
                    double t);

/* Take the next queued event (1) or 0 when none. */
int gnc_pilot_next_event(gnc_pilot *p, gnc_event *out);

/* A fleet's pilots, for the engine's control hook: ctx is an array of
 * gnc_pilot, one per vehicle. The signature is eng_control_fn's. */
void gnc_fleet_control(void *ctx, int vehicle, uint64_t n, const dyn_state *s,
                       dyn_command *cmd);


/* ------------------------------------------------------------------------
 * Step responses (docs/autonomy.md's tables; tests and `auvsim bench gnc`)
 * ---------------------------------------------------------------------- */

typedef enum gnc_response_kind {
    GNC_RESPONSE_HEADING, /* a heading step, rudder */
    GNC_RESPONSE_DEPTH,   /* a depth step, stern planes (bow planes on their loop) */
} gnc_response_kind;

typedef struct gnc_response {
    double step;       /* the step asked (rad or m) */
    double rise_s;     /* from 10 % to 90 % of the step, s */
    double overshoot;  /* the largest excursion beyond the step, % of the step */
    double settle_s;   /* the last time the error was outside 2 % of the step, s */
    double final_err;  /* error at the end (rad or m) */
    int reversals;     /* the fin's direction changes (0.5 deg hysteresis) */
    double fin_travel; /* the fin's total travel, rad */
    double fin_max;    /* its largest deflection, rad */
    int bow_reversals; /* depth steps: the bow planes' direction changes */
} gnc_response;

/* Fly a step from straight and level flight at U (open world, 50 m deep,
 * rk4 at 0.01 s, the autopilot at 10 Hz) for `seconds`, and measure it.
 * 0, or -1 with err (the design failed or the run blew up). */
int gnc_step_response(const dyn_vehicle *v, gnc_law law, gnc_response_kind kind, double U,
                      double step, double seconds, gnc_response *out, gnc_error *err);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_GNC_H */
