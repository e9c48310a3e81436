/* SPDX-License-Identifier: MIT
 * eng.h: auvsim's engine, the contract. The only module that starts threads.
 *
 * The shape is the thesis's Fig 6.15: six equation-of-motion workers meet at
 * barriers and feed a dynamics thread, which hands a triple-buffered snapshot
 * (the H-matrix and everything the panels show) to the render thread one
 * frame behind, while a terrain thread builds the VTRA meshes.
 *
 *   - eng_fleet: N vehicles stepped together by one calling thread plus
 *     worker threads, in one of three modes (serial, equation workers, fleet
 *     blocks). Results are bit-identical in every mode and for any worker
 *     count: each vehicle's arithmetic is the same dyn_ functions on the same
 *     inputs in the same order, whoever runs them; no float is ever reduced
 *     across threads.
 *   - eng_sim: the real-time simulator around one fleet: a dynamics thread
 *     pacing fixed steps against the monotonic clock, a lock-free command
 *     queue in, snapshots out, pause / single step / time scale, messages to
 *     the main thread.
 *
 * Units and frames as in dyn.h (SI, NED world, body x forward z down).
 * Threads: every eng_ function is called from one owning thread unless its
 * comment says otherwise.
 */
#ifndef AUVSIM_ENG_H
#define AUVSIM_ENG_H

#include "dyn.h"
#include "ter.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct eng_error {
    char msg[512];
} eng_error;

/* ------------------------------------------------------------------------
 * Topology and placement (hwloc)
 * ---------------------------------------------------------------------- */

typedef struct eng_topology {
    int cores;     /* physical cores hwloc sees */
    int pus;       /* processing units (hardware threads) */
    int numa;      /* NUMA nodes */
    char desc[160];
} eng_topology;

/* A loaded hwloc topology, shared read-only by the threads it places. */
typedef struct eng_topo eng_topo;
eng_topo *eng_topo_create(void); /* never NULL: falls back to sysconf */
void eng_topo_destroy(eng_topo *t);
eng_topology eng_topo_info(const eng_topo *t);

/* Roles a thread can be placed for with --pin. */
typedef enum eng_role {
    ENG_ROLE_DYNAMICS, /* the dynamics thread (also the fleet's thread 0) */
    ENG_ROLE_WORKER,   /* equation / fleet workers 1.. */
    ENG_ROLE_RENDER,
    ENG_ROLE_TERRAIN,
    ENG_ROLE_COUNT
} eng_role;

/* Bind the calling thread to a core chosen for (role, index): the dynamics
 * thread and workers go round the cores from core 0, render and terrain from
 * the last core down. Returns the core index, or -1 when binding was refused
 * (containers may refuse): then `why` says so and the thread runs unbound.
 * Any thread may call it. */
int eng_topo_pin_self(eng_topo *t, eng_role role, int index, char *why, size_t why_size);

/* ------------------------------------------------------------------------
 * Fleets
 * ---------------------------------------------------------------------- */

typedef enum eng_mode {
    ENG_MODE_AUTO,      /* choose from the measured costs (see eng_fleet_reason) */
    ENG_MODE_SERIAL,    /* the calling thread steps every vehicle */
    ENG_MODE_EQUATIONS, /* per integrator stage: the six equations of every
                           vehicle as tasks (equation x vehicle block) on the
                           workers, the stage sums and integration by blocks:
                           the thesis's six workers meeting at barriers */
    ENG_MODE_FLEET,     /* whole vehicle steps by blocks of vehicles, one
                           barrier per step */
    ENG_MODE_COUNT
} eng_mode;

const char *eng_mode_name(eng_mode m);   /* "auto", "serial", "equations", "fleet" */
eng_mode eng_mode_find(const char *name); /* ENG_MODE_COUNT if unknown */

/* A per-vehicle controller (an autopilot): called at the start of every
 * step n of vehicle `vehicle` (not frozen) with its state, before the
 * integration, on whichever thread steps that vehicle; it may rewrite the
 * vehicle's commands. It must touch only that vehicle's data behind ctx, so
 * that the fleet stays bit-identical in every mode and worker count. */
typedef void eng_control_fn(void *ctx, int vehicle, uint64_t n, const dyn_state *s,
                            dyn_command *cmd);

typedef struct eng_fleet_def {
    const dyn_vehicle *vehicle; /* shared, read-only while the fleet lives */
    int count;                  /* vehicles, 1 .. 100000 */
    eng_mode mode;
    int workers;        /* threads besides the caller; 0 = serial. For
                           ENG_MODE_AUTO a negative value means "as many as
                           the cores allow" */
    bool pin;           /* bind threads to cores (hwloc); the creating thread
                           (thread 0) is bound to core 0 until eng_fleet_destroy,
                           which gives it back its former binding when called
                           on that thread */
    dyn_integrator integrator;
    double dt;          /* s */
    dyn_env env;
    int block;          /* vehicles per block (0: chosen) */
    eng_control_fn *control; /* NULL: the commands are left as they are */
    void *control_ctx;
} eng_fleet_def;

eng_fleet_def eng_fleet_default_def(void);

typedef struct eng_fleet eng_fleet;

/* Create the fleet (all vehicles at dyn_state_zero(), commands zero) and
 * start its workers. NULL with err set on bad parameters. */
eng_fleet *eng_fleet_create(const eng_fleet_def *def, eng_error *err);
/* Join the workers and free everything. Safe at any time between steps. */
void eng_fleet_destroy(eng_fleet *f);

/* Contiguous per-vehicle arrays, count long: write initial states and
 * commands between steps. */
dyn_state *eng_fleet_states(eng_fleet *f);
dyn_command *eng_fleet_commands(eng_fleet *f);
/* Forces at the start of the last step, per vehicle (and in .floor the
 * floor under it at the step's end, dyn_forces). */
const dyn_forces *eng_fleet_forces(const eng_fleet *f);
int eng_fleet_count(const eng_fleet *f);

/* One step of dt for every vehicle. A vehicle whose state turns NaN or inf
 * is frozen (left as it was, skipped from then on) and its message kept;
 * the rest go on. Returns the number of vehicles frozen by this step. */
int eng_fleet_step(eng_fleet *f);
/* Replace the vehicle parameters (an on-line coefficient edit); between
 * steps only. */
void eng_fleet_set_vehicle(eng_fleet *f, const dyn_vehicle *v);
/* Frozen vehicles: the count, and vehicle i's message (NULL if not frozen). */
int eng_fleet_frozen_count(const eng_fleet *f);
const char *eng_fleet_frozen_reason(const eng_fleet *f, int i);

/* What the fleet runs as: the mode after AUTO was resolved, the thread
 * count, and one sentence saying why. */
eng_mode eng_fleet_mode(const eng_fleet *f);
int eng_fleet_threads(const eng_fleet *f); /* threads stepping, caller included */
const char *eng_fleet_reason(const eng_fleet *f);
/* Where each thread runs after --pin ("dynamics on core 0, ..."), or why not.
 * The workers write it as they start: eng_fleet_placement is for the
 * fleet's own thread; any other thread copies it (under its lock). */
const char *eng_fleet_placement(const eng_fleet *f);
void eng_fleet_placement_copy(const eng_fleet *f, char *buf, size_t size);

/* Barrier statistics: rounds waited, and the mean and the worst time per
 * round measured by the coordinating thread (s). The fleet's own thread. */
typedef struct eng_barrier_stats {
    uint64_t rounds;
    double mean_wait_s;
    double max_wait_s;
} eng_barrier_stats;
eng_barrier_stats eng_fleet_barrier_stats(const eng_fleet *f);

/* Hash of every vehicle's state bytes, in vehicle order (FNV-1a). */
uint64_t eng_fleet_hash(const eng_fleet *f);

/* ------------------------------------------------------------------------
 * Commands in: a lock-free single-producer single-consumer queue
 * ---------------------------------------------------------------------- */

typedef enum eng_cmd_kind {
    ENG_CMD_ACTUATOR, /* set actuator `key` (dyn_actuator) to value (rad / rpm) */
    ENG_CMD_PAUSE,    /* value != 0 pauses, 0 resumes */
    ENG_CMD_STEP,     /* while paused: take one step */
    ENG_CMD_TIME_SCALE, /* value: 0.1 .. 100, or 0 for as fast as possible */
    ENG_CMD_SET_PARAM,  /* set vehicle parameter `key` (dyn_param_id) to value */
    ENG_CMD_CONTROL,    /* for the controller: key and value handed to
                           eng_sim_def.control_command at the step boundary
                           (the autopilot's take-over and hand-back) */
    ENG_CMD_FAULT,      /* strike fault `key` (dyn_fault_kind) with value (the jam
                           angle, rad, or the fraction of RPM_MAX); recorded as a
                           tape fault line */
    ENG_CMD_SENSOR_FAULT, /* a sensor fault `key` (dyn_sensor_fault_name) struck
                             on the controller's sensors, value its drift rate:
                             nothing applied here, recorded as a tape
                             sensor_fault line */
} eng_cmd_kind;

typedef struct eng_cmd {
    eng_cmd_kind kind;
    int key;
    double value;
    double t; /* sim time it is stamped with; it acts from the first step
                 starting at or after t (negative: as soon as possible) */
} eng_cmd;

#define ENG_QUEUE_CAPACITY 1024 /* a power of two */

typedef struct eng_queue {
    eng_cmd slots[ENG_QUEUE_CAPACITY];
    _Alignas(64) _Atomic uint32_t head; /* written by the consumer */
    _Alignas(64) _Atomic uint32_t tail; /* written by the producer */
} eng_queue;

void eng_queue_init(eng_queue *q);
/* Producer side. false when full (the command is not queued). */
bool eng_queue_push(eng_queue *q, const eng_cmd *c);
/* Consumer side: the oldest command, without removing it. */
bool eng_queue_peek(eng_queue *q, eng_cmd *out);
void eng_queue_pop(eng_queue *q);

/* ------------------------------------------------------------------------
 * Snapshots out: a lock-free triple buffer
 * ---------------------------------------------------------------------- */

/* How the dynamics thread and its fleet run, measured on the dynamics
 * thread and published with every snapshot (so a reader never races the
 * writer): the Engine panel and `pilot --verbose` show it. */
typedef struct eng_run_stats {
    int mode;               /* eng_mode the fleet runs as (AUTO resolved) */
    int threads;            /* threads stepping: the dynamics thread + workers */
    uint64_t bar_rounds;    /* barrier (or stage hand-off) rounds since start */
    double rounds_per_step; /* bar_rounds / steps */
    double bar_mean_wait_s; /* the dynamics thread's mean wait per round */
    double bar_max_wait_s;  /* and its worst */
    double cpu_share;       /* dynamics thread CPU time / wall time, last ~0.5 s */
    double step_mean_s;     /* wall time of eng_fleet_step, mean over the last ~0.5 s */
    int rt_priority;        /* SCHED_FIFO priority of the dynamics thread and its
                               workers, 0 when they run at normal priority */
} eng_run_stats;

#define ENG_CONTROL_REPORT_MAX 49152 /* bytes of a controller's report (the window's
                                        mission report, with its last 64 events) */

/* Everything the render thread and the panels read of one step. */
typedef struct eng_snapshot {
    uint64_t step;      /* steps taken since start */
    double t;           /* sim time, s */
    double hmatrix[16]; /* world = H body, column-major (dyn_state_hmatrix) */
    dyn_state state;
    double phi, theta, psi; /* Euler angles, rad */
    double heading;         /* [0, 2 pi) */
    dyn_forces forces;      /* at the start of the step: parts, tau, nu_dot */
    dyn_command cmd;        /* commands in force (the faults' holds included) */
    dyn_faults faults;      /* the actuator faults in force (tape lines, keys) */
    dyn_sensor_faults sensor_faults; /* the autopilot's sensors' faults struck (keys, a
                                        replay's sensor_fault lines): shown, never applied */
    bool paused;
    bool frozen;            /* the vehicle blew up and is held */
    double time_scale;      /* 0: as fast as possible */
    double real_time_factor; /* measured: sim seconds per wall second */
    uint64_t late_steps;    /* steps that ran late (host stalls) */
    double slipped_s;       /* sim time given up after stalls */
    double wall_s;          /* CLOCK_MONOTONIC when published: a reader's age of it */
    eng_run_stats run;      /* the threads as they run (the Engine panel) */
    /* The controller's report of this step (eng_sim_def.control_report):
     * control_size bytes the engine carries and never reads, so that the
     * render thread sees the autopilot's state of the very step it draws. */
    size_t control_size;
    _Alignas(16) unsigned char control[ENG_CONTROL_REPORT_MAX];
} eng_snapshot;

/* Three slots; the writer always has one, the reader one, and the third is
 * the newest complete one. An atomic exchange swaps them, so neither side
 * ever waits and a reader never sees a torn snapshot. */
typedef struct eng_triple {
    eng_snapshot slot[3];
    _Atomic unsigned middle; /* index of the shared slot | ENG_TRIPLE_FRESH */
    unsigned back;           /* writer's slot */
    unsigned front;          /* reader's slot */
    bool reader_has;         /* the reader has taken at least one snapshot */
} eng_triple;

void eng_triple_init(eng_triple *tb);
/* Writer: the slot to fill, then publish it. */
eng_snapshot *eng_triple_write_slot(eng_triple *tb);
void eng_triple_publish(eng_triple *tb);
/* Reader: takes the newest published snapshot if there is a new one (true),
 * and returns the reader's slot either way (NULL before the first). */
const eng_snapshot *eng_triple_read(eng_triple *tb, bool *fresh);

/* ------------------------------------------------------------------------
 * The real-time simulator
 * ---------------------------------------------------------------------- */

typedef struct eng_sim_def {
    eng_fleet_def fleet;   /* count 1 for piloting */
    dyn_state init;        /* initial state of vehicle 0 (and of all, for fleets) */
    dyn_command init_cmd;
    double time_scale;     /* 1 = real time; 0 = as fast as possible */
    int max_catch_up;      /* steps taken at once after a stall before time slips (default 10) */
    bool start_paused;
    const dyn_tape *tape;  /* replayed into the command stream, or NULL */
    /* The actuator faults in force at the start (a sim restarted mid-flight
     * keeps them; the recorder writes them at t = 0). Zero: none. */
    dyn_faults init_faults;
    /* The sensor faults struck before the start (ENG_CMD_SENSOR_FAULT's, a
     * replay's): carried on, and written at t = 0 as sensor_fault lines, so
     * that a tape started mid-flight says the sensor was failed. */
    dyn_sensor_faults init_sensor_faults;
    const char *record_path; /* record every applied command to this tape, or NULL */
    const char *vehicle_name; /* for the recorder's header comment */
    double stop_at;        /* stop stepping at this sim time (<= 0: never) */
    /* > 0: run the dynamics thread (and the workers it starts, which inherit
     * it) under SCHED_FIFO at this priority, so that a loaded machine does
     * not make steps late. Refused (no privilege): a message, and normal
     * priority. */
    int rt_priority;
    /* Called on the dynamics thread before the first step (n = 0) and after
     * every step n with the state of vehicle 0 at t = n dt: `auvsim run`
     * writes its CSV from here. May be NULL. */
    void (*hook)(void *user, uint64_t n, const dyn_state *s);
    void *hook_user;
    /* Called on the dynamics thread right after `hook`, with every vehicle
     * of the fleet (count states, the forces at the start of the step just
     * taken with their contacts, and frozen[i] != 0 when vehicle i blew up
     * and is held): the DIS link publishes each vehicle as an entity from
     * here. It must not block (hand the data on through a lock-free queue). */
    void (*fleet_hook)(void *user, uint64_t n, double t, const dyn_state *states,
                       const dyn_forces *forces, int count, const uint8_t *frozen);
    void *fleet_hook_user;
    /* With fleet.control set, the sim calls the controller itself, on the
     * dynamics thread at the start of every step n (after the queue's and
     * the tape's commands, before the integration: the inputs the fleet
     * would give it), so that the recorder writes the commands it issued at
     * the step they act on and a replay of the tape alone reproduces the
     * run. Both hooks below get fleet.control_ctx and run on the dynamics
     * thread; either may be NULL. control_command takes ENG_CMD_CONTROL's
     * key and value between steps, before step n. control_report writes at
     * most `size` bytes of the controller's state after step n (s: vehicle
     * 0's state at t = n dt) into the snapshot and returns how many. */
    void (*control_command)(void *ctx, uint64_t n, int key, double value);
    size_t (*control_report)(void *ctx, uint64_t n, const dyn_state *s, void *out, size_t size);
} eng_sim_def;

eng_sim_def eng_sim_default_def(void);

typedef struct eng_sim eng_sim;

/* Create and start the dynamics thread (and the fleet's workers). */
eng_sim *eng_sim_create(const eng_sim_def *def, eng_error *err);
/* Stop at the next step boundary, join every thread, free everything. */
void eng_sim_destroy(eng_sim *s);

/* Main/UI thread (the queue's single producer): */
bool eng_sim_command(eng_sim *s, const eng_cmd *c);
/* Render thread: the newest complete snapshot (one frame behind). */
const eng_snapshot *eng_sim_snapshot(eng_sim *s, bool *fresh);
/* Main thread: the next message from any engine thread, or false. */
bool eng_sim_message(eng_sim *s, char *buf, size_t size);
/* True once the dynamics thread has stopped (stop_at reached or error). */
bool eng_sim_finished(eng_sim *s);
/* Block until finished (stop_at must be set, or another thread stops it). */
void eng_sim_wait(eng_sim *s);

/* Why the simulation stopped early (a blow-up, a recorder write error), or
 * "" when it has not. */
const char *eng_sim_failure(eng_sim *s);
/* The fleet the dynamics thread steps: its mode, reason and placement (read
 * them only; valid from create to destroy). */
const eng_fleet *eng_sim_fleet(const eng_sim *s);

/* ------------------------------------------------------------------------
 * The terrain thread
 *
 * Builds VTRA meshes around the observer with the current settings and
 * hands finished meshes to the render thread through a triple buffer: the
 * render thread takes the newest one and never waits; the terrain thread
 * always has a free buffer to build into. Auto-resolution chooses the level
 * count (and the horizon from the altitude) from the frame times the render
 * thread reports, through terrain/'s pure controller. With a pager, cells
 * are paged in around the observer and the mesh is built on its window.
 * ---------------------------------------------------------------------- */

/* Where the camera is, as the render thread last drew it. */
typedef struct eng_observer {
    double x, y, z;       /* world, m (z = depth) */
    double heading, pitch; /* rad; pitch up positive */
    double hfov, vfov;    /* full angles, rad */
    double far_dist;      /* m */
    double speed;         /* m/s, for the pager's trigger */
} eng_observer;

typedef struct eng_terrain_settings {
    ter_vtra_params vtra; /* horizon, levels, finest step, morph */
    bool auto_res;        /* let the controller choose horizon and levels */
    bool cull;            /* heading-sector clip and per-block frustum test */
} eng_terrain_settings;

/* One finished mesh: read-only for the render thread until it acquires the
 * next one. */
typedef struct eng_terrain_mesh {
    ter_mesh mesh;           /* vertices relative to mesh.origin_x/y */
    const uint32_t *draw_index; /* triangles to draw: culled or all */
    size_t draw_tris;
    ter_cull_stats cull;     /* when culling was on */
    eng_terrain_settings used; /* the settings it was built with (levels as chosen) */
    eng_observer at;         /* the observer it was built for */
    uint64_t generation;     /* increases with every mesh */
    double build_ms;         /* measured build (+ cull) time */
    bool incremental;        /* built by ter_vtra_update */
    const ter_grid *grid;    /* the grid it was built on (pager window or the world) */
} eng_terrain_mesh;

typedef struct eng_terrain_def {
    const ter_grid *grid;     /* the world; read-only while the thread runs */
    ter_pager *pager;         /* or a pager (then grid may be NULL); driven by the thread */
    eng_terrain_settings settings;
    ter_auto_params auto_params;
    bool pin;                 /* place the thread (hwloc), ENG_ROLE_TERRAIN */
} eng_terrain_def;

eng_terrain_def eng_terrain_default_def(void);

typedef struct eng_terrain eng_terrain;

eng_terrain *eng_terrain_create(const eng_terrain_def *def, eng_error *err);
/* Stops and joins the thread; frees every buffer (acquired meshes too). */
void eng_terrain_destroy(eng_terrain *t);
/* Render thread: where the camera is now. Never blocks on the builder. */
void eng_terrain_set_observer(eng_terrain *t, const eng_observer *o);
/* UI/render thread: new settings (the terrain panel). */
void eng_terrain_set_settings(eng_terrain *t, const eng_terrain_settings *s);
/* Render thread: the last frame's time, for auto-resolution. */
void eng_terrain_frame_time(eng_terrain *t, double frame_ms);
/* Render thread: the newest finished mesh (NULL before the first); *fresh
 * says whether it is new since the last call. Valid until the next call. */
const eng_terrain_mesh *eng_terrain_acquire(eng_terrain *t, bool *fresh);
/* Block until a mesh for the current observer and settings is published
 * (tests, --frames runs that want a deterministic first frame). */
void eng_terrain_wait_current(eng_terrain *t);
/* The level count and horizon auto-resolution chose last (for the panel). */
void eng_terrain_chosen(eng_terrain *t, int *horizon, int *levels);
/* The last build error ("" when none), e.g. settings the grid cannot take. */
void eng_terrain_error(eng_terrain *t, char *buf, size_t size);
/* Where the thread runs after --pin ("core 1", why not, or "unpinned"). */
void eng_terrain_placement(eng_terrain *t, char *buf, size_t size);

/* ------------------------------------------------------------------------
 * The render thread (issue 6; engine/eng_render_thread.c)
 *
 * engine/ is the only module that starts threads, so the piloting window's
 * render thread is started here, while what it does belongs to ui/: the
 * thread calls start(user) once (ui makes its GL context current there and
 * creates the renderer), then frame(user) until frame returns false or
 * eng_render_destroy asks it to stop, then stop(user) (the renderer is
 * destroyed on the thread that owns the context).
 * ---------------------------------------------------------------------- */

typedef struct eng_render_def {
    void (*start)(void *user);  /* may be NULL */
    bool (*frame)(void *user);  /* one frame; false: stop */
    void (*stop)(void *user);   /* may be NULL */
    void *user;
    bool pin;                   /* place the thread (hwloc), ENG_ROLE_RENDER */
} eng_render_def;

typedef struct eng_render eng_render;

/* Start the render thread (main thread). NULL with err set on failure. */
eng_render *eng_render_create(const eng_render_def *def, eng_error *err);
/* Ask it to stop after the frame in progress and join it. */
void eng_render_destroy(eng_render *r);
/* True once frame() has returned false (or stop() has run). Any thread. */
bool eng_render_finished(const eng_render *r);
/* Where the thread runs after --pin ("core 1", why not, "unpinned", or
 * "starting" before the thread has placed itself). Any thread. */
void eng_render_placement(const eng_render *r, char *buf, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* AUVSIM_ENG_H */
