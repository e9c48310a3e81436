/* SPDX-License-Identifier: MIT
 * auvsim run: a vehicle through a tape, headless, as fast as possible, with
 * the CSV of shared/docs/interfaces.md and a summary on stdout. */
#include "cli_dis.h"
#include "cli_util.h"
#include "wld.h"

#include "dyn.h"
#include "eng.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The most steps one run takes: 1e9 (DYN_TAPE_MAX_TIME at the default dt;
 * hours of wall time), checked before any count is converted to an integer. */
#define RUN_MAX_STEPS 1e9

/* Steps of dt that make up `span` (0 <= span, checked against
 * RUN_MAX_STEPS first) into *steps; 1 when span is not a whole number of
 * steps (to a millionth of a step: *steps is then the nearest), -1 when
 * there would be more than RUN_MAX_STEPS. */
static int whole_steps(double span, double dt, long *steps)
{
    double n = span / dt;
    if (!(n >= 0 && n <= RUN_MAX_STEPS))
        return -1;
    long k = lround(n);
    *steps = k;
    return fabs(n - (double)k) > 1e-6 ? 1 : 0;
}

static void csv_row(FILE *f, double t, const dyn_state *s, double psi_cont)
{
    double phi, theta, psi;
    dyn_state_euler(s, &phi, &theta, &psi);
    (void)psi;
    fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,"
               "%.10g,%.10g,%.10g,%.10g,%.10g\n",
            t, s->pos[0], s->pos[1], s->pos[2], phi, theta, psi_cont, s->nu[0], s->nu[1],
            s->nu[2], s->nu[3], s->nu[4], s->nu[5], s->act[0], s->act[1], s->act[2], s->act[3],
            s->act[4]);
}

/* "S,DIR[,W]": speed, the direction the water flows toward (degrees
 * clockwise from north), and an optional vertical speed (down positive). */
static int parse_current(const char *text, dyn_env *env)
{
    double v[3] = {0, 0, 0};
    if (cli_doubles(text, v, 2, 3) < 0 || v[0] < 0) {
        fprintf(stderr, "auvsim run: --current '%s': expected SPEED,DIRECTION[,VERTICAL] "
                        "(m/s, degrees, m/s), speed >= 0\n",
                text);
        return -1;
    }
    env->current[0] = v[0] * cos(v[1] * DYN_DEG);
    env->current[1] = v[0] * sin(v[1] * DYN_DEG);
    env->current[2] = v[2];
    return 0;
}

/* What the dynamics thread's per-step hook writes to. */
typedef struct run_out {
    FILE *csv;
    long every;
    uint64_t last_n; /* the final step: its row is written even off the grid */
    double dt;
    double psi_cont;
    dyn_state last;
    /* Contact events (constrained worlds): a contact begins when a feature
     * touched now was not touched at the step before. */
    const dyn_vehicle *v;
    const dyn_env *env;
    FILE *events;
    unsigned prev_features;
    long contacts_by_material[DYN_MAT_COUNT];
    long contacts;
    double deepest;
    uint64_t step; /* the last step the hook saw */
    net_link *dis; /* the DIS link, or NULL */
    const wld_world *wld; /* the batch look-ahead of a paged world (wld_look_ahead) */
} run_out;

/* The event log's header (docs/constraints.md). */
#define RUN_EVENTS_HEADER "t,vehicle,x,y,z,normal_speed,material,feature,depth,force\n"

static void run_contacts(run_out *o, uint64_t n, const dyn_state *s)
{
    dyn_contact_set set;
    const dyn_contact *fresh[DYN_FEAT_COUNT];
    const int nf = cli_contact_onsets(o->v, s, o->env, &o->prev_features, &set, fresh);
    for (int k = 0; k < set.kept; k++)
        if (set.c[k].feature != DYN_FEAT_SURFACE && set.c[k].depth > o->deepest)
            o->deepest = set.c[k].depth;
    cli_dis_collisions(o->dis, 0, (double)n * o->dt, s, fresh, nf);
    for (int k = 0; k < nf; k++) {
        const dyn_contact *c = fresh[k];
        o->contacts++;
        o->contacts_by_material[c->material]++;
        if (o->events)
            fprintf(o->events, "%.10g,0,%.6f,%.6f,%.6f,%.6f,%s,%s,%.6f,%.3f\n",
                    (double)n * o->dt, c->point[0], c->point[1], c->point[2], c->speed,
                    dyn_material_name((dyn_material)c->material),
                    dyn_feature_name((dyn_feature)c->feature), c->depth, c->force);
    }
}

/* On the dynamics thread, after every step: psi kept continuous through
 * north, a CSV row every `every` steps. */
static void run_hook(void *user, uint64_t n, const dyn_state *s)
{
    run_out *o = user;
    double psi;
    dyn_state_euler(s, NULL, NULL, &psi);
    o->psi_cont = dyn_angle_unwrap(o->psi_cont, psi);
    if (o->csv && (n % (uint64_t)o->every == 0 || n == o->last_n))
        csv_row(o->csv, (double)n * o->dt, s, o->psi_cont);
    if (dyn_env_constrained(o->env))
        run_contacts(o, n, s);
    o->last = *s;
    o->step = n;
    if (o->wld && n % WLD_LOOK_AHEAD_STEPS == 0)
        wld_look_ahead(o->wld, s, 1, WLD_LOOK_AHEAD_S);
}

/* On the dynamics thread, after run_hook: every vehicle to the DIS link
 * (which decides what is due and never blocks). */
static void run_dis_hook(void *user, uint64_t n, double t, const dyn_state *states,
                         const dyn_forces *forces, int count, const uint8_t *frozen)
{
    (void)n;
    (void)forces; /* contacts go out from run_contacts, with the events CSV */
    run_out *o = user;
    cli_dis_publish(o->dis, t, states, count, frozen);
}

/* A recorded flight's sensor faults (sensor_fault lines) are reported, not
 * applied: the tape drives the actuators, and the autopilot's answer to the
 * fault is in the commands that follow, so the replay is the flight. */
static void note_sensor_faults(const char *tape_path, const dyn_tape *tape)
{
    for (int i = 0; i < tape->sensor_fault_count; i++) {
        const dyn_tape_sensor_fault *f = &tape->sensor_faults[i];
        fprintf(stderr, "%s:%d: note: sensor fault %s at %g s in the recorded flight (the "
                        "autopilot's answer is in the commands that follow; nothing to apply)\n",
                tape_path, f->line, dyn_sensor_fault_name(f->kind), f->t);
    }
}

/* A command beyond the vehicle's limits is not an error (the actuator
 * saturates, as on the real vehicle) but the user is told once per key. */
static long warn_clipped(const char *tape_path, const dyn_vehicle *v, const dyn_tape *tape)
{
    int warned[DYN_ACT_COUNT] = {0};
    long clipped = dyn_command_clipped_count(v, &tape->init_cmd);
    for (int i = 0; i < tape->event_count; i++)
        clipped += dyn_command_clip_message(v, tape->events[i].key, tape->events[i].value, NULL, 0);
    for (int a = 0; a < DYN_ACT_COUNT; a++) {
        double val = tape->init_cmd.act[a];
        if (fabs(val) > v->act_max[a] * (1 + 1e-12) && !warned[a]) {
            warned[a] = 1;
            fprintf(stderr, "%s: warning: init %s=%g is beyond the vehicle's limit %g: the "
                            "forces use the limit\n",
                    tape_path, dyn_actuator_name((dyn_actuator)a),
                    a == DYN_ACT_RPM ? val : val / DYN_DEG,
                    a == DYN_ACT_RPM ? v->act_max[a] : v->act_max[a] / DYN_DEG);
        }
    }
    for (int i = 0; i < tape->event_count; i++) {
        const dyn_tape_event *e = &tape->events[i];
        int a = e->key;
        if (fabs(e->value) > v->act_max[a] * (1 + 1e-12) && !warned[a]) {
            warned[a] = 1;
            fprintf(stderr, "%s:%d: warning: %s=%g is beyond the vehicle's limit %g: the "
                            "actuator saturates there\n",
                    tape_path, e->line, dyn_actuator_name((dyn_actuator)a),
                    a == DYN_ACT_RPM ? e->value : e->value / DYN_DEG,
                    a == DYN_ACT_RPM ? v->act_max[a] : v->act_max[a] / DYN_DEG);
        }
    }
    return clipped;
}

/* What the command line asked for, checked. */
typedef struct run_opts {
    const char *vehicle, *tape_path, *csv_path, *events_path, *world;
    double dt, every, duration, scale;
    dyn_integrator integ;
    eng_mode mode;
    long workers;
    double current[3];
    int pin, verbose, quiet;
    cli_dis_opts dis;
} run_opts;

static const char RUN_USAGE[] =
    "auvsim run --vehicle F --tape F [--dt S] [--integrator rk4|euler|modified-euler] "
    "[--duration S] [--csv F] [--csv-every S] [--workers N] [--world W] [--events F] "
    "[--dis HOST:PORT ...]";

/* Returns -1 for --help (exit 0), CLI_USAGE on a bad flag, else 0. */
static int run_parse_args(int argc, char **argv, run_opts *o)
{
    const char *dt_s = NULL, *integ_s = NULL, *dur_s = NULL, *every_s = NULL,
               *workers_s = NULL, *quiet = NULL, *scale_s = NULL, *pin = NULL, *verbose = NULL,
               *current_s = NULL;
    memset(o, 0, sizeof *o);
    const cli_flag base[] = {
        {"--vehicle", "F", &o->vehicle, "vehicle file (default: the built-in vehicles/nps_auv2.h)"},
        {"--tape", "F", &o->tape_path, "the tape to run (required)"},
        {"--dt", "S", &dt_s, "integration step, s (default 0.01)"},
        {"--integrator", "NAME", &integ_s, "rk4 | euler | modified-euler (default rk4)"},
        {"--duration", "S", &dur_s, "run length, s (default: the tape's end, else last event + 10)"},
        {"--csv", "F", &o->csv_path, "write the CSV of interfaces.md here ('-' for stdout)"},
        {"--csv-every", "S", &every_s, "CSV row interval, s, a multiple of dt (default 0.1)"},
        {"--workers", "N", &workers_s,
         "equation workers: 0 = serial, N = the six equations on N worker threads, "
         "auto = chosen from measured costs (default)"},
        {"--time-scale", "X", &scale_s,
         "0 = as fast as possible (default); X = X times real time (0.01 to 1000)"},
        {"--pin", NULL, &pin, "place the threads on cores (hwloc)"},
        {"--verbose", NULL, &verbose, "say how the run was executed and where threads ran"},
        {"--world", "W", &o->world,
         "open (default) | sea | pool | bay | terrain:FILE (docs/constraints.md)"},
        {"--events", "F", &o->events_path,
         "constrained worlds: write every contact (t, vehicle, point, normal speed, "
         "material) to this CSV"},
        {"--current", "S,DIR[,W]", &current_s,
         "ocean current: speed m/s, direction it flows toward (deg from north), "
         "optional vertical m/s (down +)"},
        {"--quiet", NULL, &quiet, "no summary on stdout"},
    };
    enum { NBASE = sizeof base / sizeof base[0] };
    cli_flag flags[NBASE + CLI_DIS_NFLAGS];
    memcpy(flags, base, sizeof base);
    cli_dis_flags(&o->dis, flags + NBASE);
    const int nflags = NBASE + CLI_DIS_NFLAGS;
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, RUN_USAGE, flags, nflags, pos, 0, &npos);
    if (rc)
        return rc;
    if (!o->tape_path) {
        fprintf(stderr, "auvsim run: --tape F is required\n");
        cli_print_usage(stderr, RUN_USAGE, flags, nflags);
        return CLI_USAGE;
    }
    o->dt = 0.01, o->every = 0.1, o->duration = -1;
    o->pin = pin != NULL, o->verbose = verbose != NULL, o->quiet = quiet != NULL;
    if ((dt_s && cli_double("--dt", dt_s, &o->dt)) ||
        (every_s && cli_double("--csv-every", every_s, &o->every)) ||
        (dur_s && cli_double("--duration", dur_s, &o->duration)))
        return CLI_USAGE;
    if (dur_s && !(o->duration >= 0 && o->duration <= DYN_TAPE_MAX_TIME)) {
        fprintf(stderr, "auvsim run: --duration %g: must be from 0 to %g s (DYN_TAPE_MAX_TIME)\n",
                o->duration, DYN_TAPE_MAX_TIME);
        return CLI_USAGE;
    }
    if (!(o->dt > 0) || o->dt > 1.0) {
        fprintf(stderr, "auvsim run: --dt must be in (0, 1] s (got %g)\n", o->dt);
        return CLI_USAGE;
    }
    o->integ = DYN_RK4;
    if (integ_s) {
        o->integ = dyn_integrator_find(integ_s);
        if (o->integ == DYN_INTEGRATOR_COUNT) {
            fprintf(stderr, "auvsim run: unknown integrator '%s' (rk4, euler, modified-euler)\n",
                    integ_s);
            return CLI_USAGE;
        }
    }
    if (cli_workers("auvsim run", workers_s, &o->workers, &o->mode))
        return CLI_USAGE;
    dyn_env env = {.current = {0, 0, 0}};
    if (current_s && parse_current(current_s, &env) != 0)
        return CLI_USAGE;
    memcpy(o->current, env.current, sizeof o->current);
    if (scale_s && cli_double("--time-scale", scale_s, &o->scale))
        return CLI_USAGE;
    if (o->scale != 0 && !(o->scale >= 0.01 && o->scale <= 1000)) {
        fprintf(stderr, "auvsim run: --time-scale %g: use 0.01 to 1000, or 0\n", o->scale);
        return CLI_USAGE;
    }
    return 0;
}

/* The inputs a run reads: vehicle, world, tape, and the step counts. */
typedef struct run_inputs {
    dyn_vehicle v;
    wld_world wld; /* the floor callback points at it: never copied */
    dyn_env env;
    dyn_tape tape;
    int have_tape;
    long nsteps, nevery;
} run_inputs;

static void run_inputs_free(run_inputs *in)
{
    if (in->have_tape)
        dyn_tape_free(&in->tape);
    in->have_tape = 0;
    wld_close(&in->wld);
}

/* Returns 0 or the exit code, with the message printed. */
static int run_load_inputs(const run_opts *o, run_inputs *in)
{
    dyn_error err;
    if (cli_load_vehicle("auvsim run", o->vehicle, &in->v) != 0)
        return CLI_BAD_INPUT;
    /* The world: open (the textbook equations, bit for bit as before), or
     * bounded by the free surface, the pool or a sea floor. */
    char wmsg[600];
    int wrc = wld_open(&in->wld, o->world, &in->v, NULL, wmsg, sizeof wmsg);
    if (wrc != 0) {
        fprintf(stderr, "auvsim run: --world: %s\n", wmsg);
        return wrc == 2 ? CLI_USAGE : CLI_BAD_INPUT;
    }
    if (in->wld.warning[0])
        fprintf(stderr, "%s\n", in->wld.warning);
    memcpy(in->wld.env.current, o->current, sizeof o->current);
    in->env = in->wld.env;
    const double max_dt = dyn_env_max_dt(&in->env, o->integ);
    if (o->dt > max_dt * (1 + 1e-12)) {
        fprintf(stderr, "auvsim run: --dt %g: the %s world's contacts need dt <= %g s with %s "
                        "(docs/constraints.md, \"No tunnelling\")\n",
                o->dt, in->wld.name, max_dt, dyn_integrator_name(o->integ));
        return CLI_USAGE;
    }
    if (dyn_tape_load(o->tape_path, &in->tape, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return CLI_BAD_INPUT;
    }
    in->have_tape = 1;
    const double duration = o->duration < 0 ? dyn_tape_duration(&in->tape) : o->duration;
    const int ws = whole_steps(duration, o->dt, &in->nsteps);
    if (ws < 0) {
        if (o->duration < 0)
            fprintf(stderr, "%s: the tape's %g s at --dt %g s is %.3g steps: more than a run "
                            "takes (%g, RUN_MAX_STEPS)\n",
                    o->tape_path, duration, o->dt, duration / o->dt, RUN_MAX_STEPS);
        else
            fprintf(stderr, "auvsim run: --duration %g s at --dt %g s is %.3g steps: more than a "
                            "run takes (%g, RUN_MAX_STEPS)\n",
                    duration, o->dt, duration / o->dt, RUN_MAX_STEPS);
        return o->duration < 0 ? CLI_BAD_INPUT : CLI_USAGE;
    }
    if (ws > 0)
        fprintf(stderr, "auvsim run: note: the duration %g s is not a whole number of %g s "
                        "steps: running %ld steps (%g s)\n",
                duration, o->dt, in->nsteps, (double)in->nsteps * o->dt);
    if (whole_steps(o->every, o->dt, &in->nevery) != 0 || in->nevery <= 0) {
        fprintf(stderr, "auvsim run: --csv-every %g s is not a positive multiple of --dt %g s\n",
                o->every, o->dt);
        return CLI_USAGE;
    }
    return 0;
}

/* What the engine reported about the run. */
typedef struct run_result {
    int failed;
    double wall;
    char reason[600], placement[700];
} run_result;

static void run_simulate(const run_opts *o, run_inputs *in, run_out *out, run_result *res)
{
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = &in->v;
    d.fleet.count = 1;
    d.fleet.mode = o->mode;
    d.fleet.workers = (int)o->workers;
    d.fleet.pin = o->pin;
    d.fleet.integrator = o->integ;
    d.fleet.dt = o->dt;
    d.fleet.env = in->env;
    d.init = in->tape.init;
    d.init_cmd = in->tape.init_cmd;
    d.tape = &in->tape;
    d.time_scale = o->scale;
    d.stop_at = (double)in->nsteps * o->dt;
    d.hook = run_hook;
    d.hook_user = out;
    if (out->dis) {
        d.fleet_hook = run_dis_hook;
        d.fleet_hook_user = out;
    }
    const double t0 = now_s();
    memset(res, 0, sizeof *res);
    if (in->nsteps == 0) {
        run_hook(out, 0, &in->tape.init);
        net_link_publish(out->dis, 0, 0.0, &in->tape.init, false);
        out->last = in->tape.init;
        res->wall = now_s() - t0;
        return;
    }
    eng_error eerr;
    snprintf(eerr.msg, sizeof eerr.msg, "cannot start the simulation");
    eng_sim *sim = eng_sim_create(&d, &eerr);
    if (!sim) {
        fprintf(stderr, "auvsim run: %s\n", eerr.msg);
        res->failed = 1;
        return;
    }
    eng_sim_wait(sim);
    const char *why = eng_sim_failure(sim);
    if (why[0]) {
        /* Name the tape whose state it was: its init line, or the last
         * change the blow-up came after (the last event applied). */
        const dyn_tape *tp = &in->tape;
        int line = tp->init_line;
        const double t_fail = (double)out->step * o->dt;
        for (int i = 0; i < tp->event_count; i++)
            if (tp->events[i].t <= t_fail)
                line = tp->events[i].line;
        fprintf(stderr, "%s:%d: the simulation blew up: %s; stopped\n", o->tape_path, line,
                why);
        res->failed = 1;
    }
    snprintf(res->reason, sizeof res->reason, "%s", eng_fleet_reason(eng_sim_fleet(sim)));
    snprintf(res->placement, sizeof res->placement, "%s", eng_fleet_placement(eng_sim_fleet(sim)));
    eng_sim_destroy(sim);
    res->wall = now_s() - t0;
}

static void run_print_summary(FILE *f, const run_opts *o, const run_inputs *in,
                              const run_out *out, const run_result *res, long clipped)
{
    const dyn_state *s = &out->last;
    double phi, theta, psi;
    dyn_state_euler(s, &phi, &theta, &psi);
    const double speed = sqrt(s->nu[0] * s->nu[0] + s->nu[1] * s->nu[1] + s->nu[2] * s->nu[2]);
    const double simulated = (double)in->nsteps * o->dt;
    fprintf(f, "auvsim run: %s, %s, dt %g s, %ld steps, %g s simulated\n",
            in->v.name[0] ? in->v.name : "vehicle", dyn_integrator_name(o->integ), o->dt,
            in->nsteps, simulated);
    fprintf(f, "final pose: x %.3f m, y %.3f m, z %.3f m, roll %.2f deg, pitch %.2f deg, "
               "heading %.2f deg\n",
            s->pos[0], s->pos[1], s->pos[2], phi / DYN_DEG, theta / DYN_DEG,
            dyn_heading(s) / DYN_DEG);
    fprintf(f, "final speed: %.4f m/s (%.3f kn), u %.4f m/s\n", speed, speed / 0.514444,
            s->nu[0]);
    fprintf(f, "wall time %.4f s, real-time factor %.0fx\n", res->wall,
            res->wall > 0 ? simulated / res->wall : 0.0);
    fprintf(f, "execution: %s\n", res->reason[0] ? res->reason : "no steps");
    fprintf(f, "clipped commands: %ld (beyond the vehicle's actuator limits)\n", clipped);
    if (dyn_env_constrained(&in->env)) {
        fprintf(f, "world %s: %ld contacts (", in->wld.name, out->contacts);
        for (int m = 0; m < DYN_MAT_COUNT; m++)
            fprintf(f, "%s%s %ld", m ? ", " : "", dyn_material_name((dyn_material)m),
                    out->contacts_by_material[m]);
        fprintf(f, "), deepest penetration %.3f m\n", out->deepest);
    }
}

int cmd_run(int argc, char **argv)
{
    run_opts o;
    int rc = run_parse_args(argc, argv, &o);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    static run_inputs in; /* large (the vehicle's stations, the grid): off the stack */
    memset(&in, 0, sizeof in);
    rc = run_load_inputs(&o, &in);
    if (rc) {
        run_inputs_free(&in);
        return rc;
    }
    const long clipped = warn_clipped(o.tape_path, &in.v, &in.tape);
    note_sensor_faults(o.tape_path, &in.tape);
    cli_out events, csv;
    if (cli_out_open(&events, o.events_path, RUN_EVENTS_HEADER) != 0) {
        run_inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    if (cli_out_open(&csv, o.csv_path,
                      "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm\n") !=
        0) {
        cli_out_close(&events, 0);
        run_inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    run_out out = {csv.f, in.nevery, (uint64_t)in.nsteps, o.dt, 0, dyn_state_zero(), &in.v,
                   &in.env, events.f, 0, {0}, 0, 0, 0, NULL, &in.wld};
    dyn_state_euler(&in.tape.init, NULL, NULL, &out.psi_cont);
    rc = cli_dis_open("auvsim run", &o.dis, &in.wld, &in.v, 1, in.env.current, o.verbose,
                      &out.dis);
    if (rc) {
        cli_out_close(&events, 0);
        cli_out_close(&csv, 0);
        run_inputs_free(&in);
        return rc;
    }
    run_result res;
    run_simulate(&o, &in, &out, &res);
    int failed = res.failed;
    failed = cli_dis_close("auvsim run", out.dis) != 0 || failed;
    out.dis = NULL;
    failed = cli_out_close(&events, !failed) != 0 || failed;
    failed = cli_out_close(&csv, !failed) != 0 || failed;
    if (failed) {
        run_inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    if (o.verbose) {
        fprintf(stderr, "auvsim run: execution: %s\n", res.reason);
        fprintf(stderr, "auvsim run: threads: %s\n", res.placement);
        char pg[400];
        if (wld_pager_report(&in.wld, pg, sizeof pg))
            fprintf(stderr, "auvsim run: %s\n", pg);
    }
    if (!o.quiet)
        run_print_summary(o.csv_path && strcmp(o.csv_path, "-") == 0 ? stderr : stdout, &o, &in,
                          &out, &res, clipped);
    run_inputs_free(&in);
    return CLI_OK;
}
