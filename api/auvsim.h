/* SPDX-License-Identifier: MIT
 * auvsim.h: auvsim as a library, the whole public contract (docs/library.md).
 *
 * The NPS AUV's six-degree-of-freedom dynamics (Lewicz 1990; Healey &
 * Lienard 1993), embedded in another program: a controller under test in C
 * (this header) or in Python (the auvsim package, ctypes over this library).
 *
 *     auv_config cfg;
 *     auv_config_init(&cfg, sizeof cfg);
 *     cfg.world = "pool";
 *     auv_sim *sim;
 *     auv_error err;
 *     if (auv_sim_create(&cfg, &sim, &err) != AUV_OK) { puts(err.msg); ... }
 *     double cmd[AUV_COMMAND_LEN] = {0, 0, 0, 0, 700};   // rad, rad, rad, rad, rpm
 *     auv_sim_set_command(sim, 0, cmd, AUV_COMMAND_LEN);
 *     auv_sim_step(sim, 100);                             // 100 steps of dt
 *     auv_state s;
 *     auv_sim_state(sim, 0, &s, sizeof s);
 *     auv_sim_destroy(sim);
 *
 * Rules, once for the whole API:
 *   - Every function that can fail returns an auv_status (AUV_OK is 0) and
 *     never crashes on bad use: NULL handles or pointers, sizes that do not
 *     match, indices out of range, NaN or inf inputs, steps after a blow-up,
 *     snapshots of another version or another simulation all get a status
 *     and a message. The message of a sim's last failed call is
 *     auv_sim_error(sim); creation and tape loading write theirs to an
 *     auv_error. Nothing is printed.
 *   - Structs are plain data owned by the caller, passed with their size
 *     (sizeof) so that a program built against another version of this
 *     header gets AUV_ERR_SIZE, not corrupted memory. None of auvsim's
 *     internal types appear here.
 *   - Units SI: m, s, rad, kg, N, N m; the propeller in rpm. World axes
 *     north-east-down (z = depth, positive down); body axes x forward,
 *     y starboard, z down. Velocities are relative to the water.
 *   - Determinism: the same inputs give bit-identical states whatever the
 *     worker count, pacing or machine load; stepping through this API gives
 *     exactly the states of `auvsim run` on the same commands.
 *   - Threads: one sim is used by one thread at a time; separate sims are
 *     independent. A sim with workers > 0 runs its own worker threads inside
 *     auv_sim_step only.
 *
 * ABI: the shared library's soname is libauvsim.so.AUV_ABI_VERSION; only
 * the auv_ names below are exported. Later versions add functions and
 * struct fields at the end (the size arguments tell them apart), never
 * change the meaning of existing ones. Missions and sensors, when auvsim
 * has them, come as new functions (auv_sim_mission_*, auv_sim_sensor_*)
 * and new auv_config fields.
 */
#ifndef AUVSIM_H
#define AUVSIM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(AUVSIM_BUILDING_LIBRARY) && defined(__GNUC__)
#define AUV_API __attribute__((visibility("default")))
#else
#define AUV_API
#endif

#define AUV_VERSION_MAJOR 0
#define AUV_VERSION_MINOR 1
#define AUV_VERSION_PATCH 0
#define AUV_ABI_VERSION 0       /* the soname's number */
#define AUV_SNAPSHOT_FORMAT 1   /* the snapshot layout this library reads and writes */

/* The library's version, "0.1.0" (may differ from the header it was built
 * against: compare with AUV_VERSION_*). */
AUV_API const char *auv_version(void);

/* ------------------------------------------------------------------------
 * Errors
 * ---------------------------------------------------------------------- */

typedef enum auv_status {
    AUV_OK = 0,
    AUV_ERR_NULL,             /* a NULL handle or pointer where one is needed */
    AUV_ERR_SIZE,             /* a struct or array size that does not match */
    AUV_ERR_ARGUMENT,         /* a value out of range: index, dt, name, count */
    AUV_ERR_NONFINITE,        /* a NaN or inf input (a command, a state) */
    AUV_ERR_FILE,             /* a file that cannot be read or written */
    AUV_ERR_PARSE,            /* a vehicle file or tape with an error ("file:line: ...") */
    AUV_ERR_BLOWN_UP,         /* the state turned NaN/inf: the sim is stopped */
    AUV_ERR_SNAPSHOT_VERSION, /* a snapshot of another format or library version */
    AUV_ERR_SNAPSHOT,         /* a snapshot damaged, or of another simulation */
    AUV_ERR_MEMORY,           /* out of memory */
    AUV_ERR_SYSTEM,           /* the system refused (threads) */
    AUV_STATUS_COUNT
} auv_status;

/* "ok", "NULL argument", "size mismatch", ...; "unknown status" otherwise. */
AUV_API const char *auv_status_name(auv_status status);

/* Where creation and tape loading put their failure (may be passed NULL). */
typedef struct auv_error {
    auv_status code;
    char msg[512];
} auv_error;

/* ------------------------------------------------------------------------
 * Creating a simulation
 * ---------------------------------------------------------------------- */

typedef struct auv_config {
    size_t size;            /* sizeof(auv_config): set by auv_config_init */
    const char *vehicle;    /* vehicle file (docs/vehicle-files.md); NULL: the
                               built-in NPS AUV II, vehicles/nps_auv2.h */
    const char *world;      /* as `auvsim run --world`: "open" (NULL), "sea",
                               "pool", "bay", "terrain:FILE", "tiles:DIR" */
    int count;              /* vehicles, 1 .. 100000 (all of this vehicle file) */
    double dt;              /* step, s: (0, 1], and within the world's limit */
    const char *integrator; /* "rk4" (NULL), "euler", "modified-euler" */
    double current[3];      /* ocean current, world NED, m/s */
    int workers;            /* threads besides the caller: 0 serial (default),
                               N, or -1 as many as the cores allow */
    double time_scale;      /* pacing: 0 lockstep, as fast as the caller steps
                               (default); 1 real time; 0.01 .. 1000 */
} auv_config;

/* The defaults above into *cfg: count 1, dt 0.01 s, open world, rk4, no
 * current, serial, lockstep. size must be sizeof(auv_config). */
AUV_API auv_status auv_config_init(auv_config *cfg, size_t size);

typedef struct auv_sim auv_sim;

/* Load the vehicle and the world, build the simulation: every vehicle at
 * rest at the origin, level, heading north, commands zero, t = 0.
 * *out is NULL on failure. */
AUV_API auv_status auv_sim_create(const auv_config *cfg, auv_sim **out, auv_error *err);
/* Free everything (NULL is allowed). */
AUV_API void auv_sim_destroy(auv_sim *sim);

/* The message of this sim's last failed call ("" after a successful one);
 * "sim is NULL" for a NULL sim. Valid until the next call on sim. */
AUV_API const char *auv_sim_error(const auv_sim *sim);
/* Warnings from loading (names a vehicle file leaves at their defaults),
 * "" when none. */
AUV_API const char *auv_sim_notes(const auv_sim *sim);

/* What the sim is: vehicles, dt, the vehicle's name, the world's name. */
AUV_API int auv_sim_count(const auv_sim *sim);   /* 0 for NULL */
AUV_API double auv_sim_dt(const auv_sim *sim);   /* 0 for NULL */
AUV_API const char *auv_sim_vehicle_name(const auv_sim *sim);
AUV_API const char *auv_sim_world_name(const auv_sim *sim);

/* ------------------------------------------------------------------------
 * State and commands
 * ---------------------------------------------------------------------- */

#define AUV_COMMAND_LEN 5 /* rudder, stern, bow_port, bow_stbd (rad), rpm */
#define AUV_STATE_LEN 21  /* doubles in auv_state */

/* One vehicle's state. pos, quat, nu and act are the integrated state
 * (setting them gives exact restarts); euler is derived on reading and
 * ignored when setting. */
typedef struct auv_state {
    double pos[3];   /* x north, y east, z depth, m */
    double quat[4];  /* attitude, unit quaternion w x y z, body to world */
    double nu[6];    /* u v w (m/s), p q r (rad/s), relative to the water */
    double act[AUV_COMMAND_LEN]; /* actuator states: rudder, stern, bow_port,
                                    bow_stbd (rad; + rudder turns to port,
                                    + stern pitches nose down), rpm */
    double euler[3]; /* roll phi, pitch theta, yaw psi (rad): phi, psi in
                        (-pi, pi], theta in [-pi/2, pi/2] */
} auv_state;

AUV_API auv_status auv_sim_state(const auv_sim *sim, int vehicle, auv_state *out, size_t size);
/* Every vehicle's state: count must be auv_sim_count(sim). */
AUV_API auv_status auv_sim_states(const auv_sim *sim, auv_state *out, int count, size_t size);
/* Set a state: finite values and a unit quaternion (|q| within 1e-9 of 1). */
AUV_API auv_status auv_sim_set_state(auv_sim *sim, int vehicle, const auv_state *s,
                                     size_t size);
/* The attitude quaternion of Euler angles (rad), for building a state. */
AUV_API void auv_quat_from_euler(double phi, double theta, double psi, double quat[4]);

/* Commanded actuator values (rad, rpm), n = AUV_COMMAND_LEN; the actuator
 * states follow them with first-order lags. A value beyond the vehicle's
 * limit saturates there (auv_sim_limits), as the real actuator does; NaN or
 * inf is refused and the commands are left as they were. Commands hold
 * until set again. */
AUV_API auv_status auv_sim_set_command(auv_sim *sim, int vehicle, const double *cmd, size_t n);
/* Every vehicle's command at once: n = count * AUV_COMMAND_LEN. */
AUV_API auv_status auv_sim_set_commands(auv_sim *sim, const double *cmds, size_t n);
AUV_API auv_status auv_sim_command(const auv_sim *sim, int vehicle, double *cmd, size_t n);
/* The actuator limits (rad, rpm), n = AUV_COMMAND_LEN. */
AUV_API auv_status auv_sim_limits(const auv_sim *sim, double *limits, size_t n);

/* ------------------------------------------------------------------------
 * Stepping
 * ---------------------------------------------------------------------- */

/* Take `steps` steps of dt (>= 0). With a time scale the library paces the
 * steps against the monotonic clock (sleeping when ahead, catching up when
 * behind, giving up time after a stall of more than 10 steps).
 * AUV_ERR_BLOWN_UP when a vehicle's state turned NaN or inf: that vehicle
 * is left as it was before the step, the message says which and why, and
 * every later step is refused until a snapshot is loaded. */
AUV_API auv_status auv_sim_step(auv_sim *sim, long steps);
/* Step until the time is t (s): the steps of dt from now to t, which must
 * not be in the past and must be a whole number of steps away (to a
 * millionth of a step). */
AUV_API auv_status auv_sim_step_to(auv_sim *sim, double t);
/* Simulated time, steps * dt, s; and the steps taken since t = 0. */
AUV_API double auv_sim_time(const auv_sim *sim);
AUV_API uint64_t auv_sim_steps(const auv_sim *sim);

/* Pacing: 0 lockstep; 1 real time; 0.01 .. 1000 times real time. */
AUV_API auv_status auv_sim_set_time_scale(auv_sim *sim, double scale);

typedef struct auv_timing {
    double time_scale;  /* as set */
    uint64_t late_steps; /* paced steps that ran more than a step late */
    double slipped_s;   /* simulated time given up after stalls, s */
    double step_wall_s; /* wall time of the last auv_sim_step call, s */
} auv_timing;
AUV_API auv_status auv_sim_timing(const auv_sim *sim, auv_timing *out, size_t size);

/* ------------------------------------------------------------------------
 * Forces and contacts (at the current state and commands: what the next
 * step's first evaluation sees)
 * ---------------------------------------------------------------------- */

#define AUV_AXES 6  /* surge X, sway Y, heave Z, roll K, pitch M, yaw N */
#define AUV_PARTS 7 /* Newton-Euler, angular-angular, linear-angular,
                       linear-linear and control, cross-flow drag,
                       hydrostatic, constraints and contact */

typedef struct auv_forces {
    double tau[AUV_AXES];    /* body-axis forces (N) and moments (N m) */
    double nu_dot[AUV_AXES]; /* accelerations M^-1 tau */
    double part[AUV_AXES][AUV_PARTS]; /* tau by axis and part */
} auv_forces;
AUV_API auv_status auv_sim_forces(const auv_sim *sim, int vehicle, auv_forces *out,
                                  size_t size);

/* One point of the hull or a fin touching a wall, floor or the surface's
 * ceiling (docs/constraints.md). */
typedef struct auv_contact {
    double point[3];  /* world position of the deepest point, m */
    double normal[3]; /* world unit normal out of the obstacle */
    double depth;     /* penetration, m */
    double speed;     /* approach speed, m/s (> 0 closing) */
    double force;     /* normal force, N (negative: silt holding) */
    int material;     /* auv_material_name() */
    int feature;      /* auv_feature_name() */
} auv_contact;
/* The deepest contacts, up to max (at most 4 are kept); *kept gets the
 * number written, *total (may be NULL) every contact point found. */
AUV_API auv_status auv_sim_contacts(const auv_sim *sim, int vehicle, auv_contact *out,
                                    int max, size_t size, int *kept, int *total);

/* Names for indices, NULL when out of range: "surge" .. "yaw";
 * "Newton-Euler" .. "constraints and contact"; "rudder" .. "rpm"; "sand", "rock",
 * "silt", "concrete", "surface"; "south wall" .. "surface", "obstacle" (the
 * obstacles of a mission, issue 12). */
AUV_API const char *auv_axis_name(int axis);
AUV_API const char *auv_part_name(int part);
AUV_API const char *auv_actuator_name(int actuator);
AUV_API const char *auv_material_name(int material);
AUV_API const char *auv_feature_name(int feature);

/* psi brought within pi of prev: a heading continuous through north, as
 * `auvsim run`'s CSV writes it. */
AUV_API double auv_angle_unwrap(double prev, double psi);

/* ------------------------------------------------------------------------
 * Snapshots: the whole state (time, every vehicle's state, command and
 * actuator faults) for exact restarts. Loading one into a sim of the same
 * vehicle, world, dt, integrator and count continues bit for bit as the
 * saved run did. Format 1 without faults; format 2 (the same, then the
 * faults) once any vehicle has one.
 * ---------------------------------------------------------------------- */

/* Bytes a snapshot of sim takes. */
AUV_API size_t auv_sim_snapshot_size(const auv_sim *sim);
/* Into a caller's buffer of `size` bytes (>= auv_sim_snapshot_size). */
AUV_API auv_status auv_sim_snapshot_save(const auv_sim *sim, void *buf, size_t size,
                                         size_t *written);
/* From bytes: AUV_ERR_SNAPSHOT_VERSION for another format or library
 * version, AUV_ERR_SNAPSHOT for damaged bytes or another simulation (the
 * message says what differs); the sim is unchanged then. Loading clears a
 * blow-up. */
AUV_API auv_status auv_sim_snapshot_load(auv_sim *sim, const void *buf, size_t size);
/* The same through a file (written to a temporary file and renamed, so a
 * failure leaves no half-written snapshot). */
AUV_API auv_status auv_sim_save(const auv_sim *sim, const char *path);
AUV_API auv_status auv_sim_load(auv_sim *sim, const char *path);

/* ------------------------------------------------------------------------
 * Tapes (docs/tapes.md): read one to replay its commands yourself
 * ---------------------------------------------------------------------- */

typedef struct auv_tape auv_tape;

AUV_API auv_status auv_tape_load(const char *path, auv_tape **out, auv_error *err);
AUV_API void auv_tape_free(auv_tape *tape);
/* The init line's state (actuators included) and commands. */
AUV_API auv_status auv_tape_init(const auv_tape *tape, auv_state *state, size_t size,
                                 double *cmd, size_t n);
/* Events in time order: event i sets actuator (0 .. 4) to value (rad, rpm)
 * from the first step starting at or after t (within a millionth of a
 * step), as `auvsim run` plays it. */
AUV_API int auv_tape_event_count(const auv_tape *tape);
AUV_API auv_status auv_tape_event(const auv_tape *tape, int i, double *t, int *actuator,
                                  double *value);
/* The run length: the end line, else the last event + 10 s. */
AUV_API double auv_tape_duration(const auv_tape *tape);

/* ------------------------------------------------------------------------
 * Actuator faults (docs/tapes.md, "Faults"): a fin jammed or lost, the
 * propeller lost or limited. A fault is the plant's, not the caller's: once
 * struck the library holds the actuator at every later step whatever
 * commands are set, as `auvsim run` does for a tape's fault lines, so that
 * the controller under test cannot command its way out of it. Replaying a
 * tape: strike each of its faults (auv_tape_fault) before the first step
 * starting at or after its time, after that step's events, and the states
 * are `auvsim run`'s bit for bit.
 * ---------------------------------------------------------------------- */

/* The kinds, the names of a tape's `fault kind=` (and of a mission's fin
 * and propeller faults). */
enum {
    AUV_FAULT_RUDDER_JAM,  /* the rudder held at value (rad) */
    AUV_FAULT_STERN_JAM,   /* the stern planes held at value (rad) */
    AUV_FAULT_BOW_JAM,     /* both bow planes held at value (rad) */
    AUV_FAULT_RUDDER_LOST, /* no force: as a fin held at 0 */
    AUV_FAULT_STERN_LOST,
    AUV_FAULT_BOW_LOST,
    AUV_FAULT_PROP_LOST,   /* the propeller stops */
    AUV_FAULT_PROP_LIMIT,  /* at most value (0 <= value < 1) of the rpm limit */
    AUV_FAULT_KINDS
};
/* "rudder_jam" .. "prop_limit"; NULL when out of range. */
AUV_API const char *auv_fault_kind_name(int kind);

/* Strike a fault on one vehicle from its next step on. value: the jam angle
 * (rad, |value| <= pi/2; the fin's limit clips it) or the propeller's
 * fraction (0 <= value < 1); ignored by the other kinds. A later fault on
 * the same fin replaces the earlier one's angle; propeller limits keep the
 * lowest. auv_sim_command reads the commands with the holds in force. */
AUV_API auv_status auv_sim_fault(auv_sim *sim, int vehicle, int kind, double value);

/* The faults in force on one vehicle. */
typedef struct auv_faults {
    unsigned struck;              /* bit (1 << kind) per kind struck */
    int count;                    /* faults struck (one kind may strike twice) */
    unsigned held;                /* bit (1 << actuator) per fin held */
    double hold[AUV_COMMAND_LEN]; /* where each held fin is held, rad (0 otherwise) */
    double rpm_fraction;          /* the propeller's limit, of the rpm limit (1: none) */
} auv_faults;
AUV_API auv_status auv_sim_faults(const auv_sim *sim, int vehicle, auv_faults *out,
                                  size_t size);
/* Repair: no faults on the vehicle from its next step (its commands stay as
 * the holds left them until set again). */
AUV_API auv_status auv_sim_clear_faults(auv_sim *sim, int vehicle);

/* A tape's fault lines in file order (times never decrease): fault i
 * strikes kind (AUV_FAULT_*) with value (rad or fraction, as auv_sim_fault)
 * at the first step starting at or after t (within a millionth of a step). */
AUV_API int auv_tape_fault_count(const auv_tape *tape);
AUV_API auv_status auv_tape_fault(const auv_tape *tape, int i, double *t, int *kind,
                                  double *value);

/* ------------------------------------------------------------------------
 * Sensor faults of a recorded flight (docs/tapes.md, "Faults"): a tape's
 * `sensor_fault` lines say what struck the autopilot's sensors in the
 * flight it recorded (a window's fault key with --mission). They are read
 * here so that a caller replaying the tape can report them; nothing is to
 * be applied (a tape drives the actuators, and the autopilot's answer to
 * the fault is in the commands that follow), as `auvsim run` reports and
 * does not apply them.
 * ---------------------------------------------------------------------- */

/* The kinds, the names of a tape's `sensor_fault kind=` (a mission's
 * sensor faults). */
enum {
    AUV_SENSOR_FAULT_DEPTH_DROPOUT,     /* no pressure depth */
    AUV_SENSOR_FAULT_DEPTH_DRIFT,       /* the depth drifts at value m/s */
    AUV_SENSOR_FAULT_COMPASS_DROPOUT,   /* no heading */
    AUV_SENSOR_FAULT_COMPASS_DRIFT,     /* the heading drifts at value rad/s */
    AUV_SENSOR_FAULT_ALTIMETER_DROPOUT, /* no altitude */
    AUV_SENSOR_FAULT_SONAR_DROPOUT,     /* no sonar returns */
    AUV_SENSOR_FAULT_KINDS
};
/* "depth_dropout" .. "sonar_dropout"; NULL when out of range. */
AUV_API const char *auv_sensor_fault_kind_name(int kind);

/* A tape's sensor_fault lines in file order (times never decrease): line i
 * struck kind (AUV_SENSOR_FAULT_*) at t in the recorded flight, with value
 * the drift's rate (m/s for the depth, rad/s for the compass; the tape's
 * deg/s converted) or 0 for a dropout. */
AUV_API int auv_tape_sensor_fault_count(const auv_tape *tape);
AUV_API auv_status auv_tape_sensor_fault(const auv_tape *tape, int i, double *t, int *kind,
                                         double *value);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_H */
