/* SPDX-License-Identifier: MIT
 * auvsim run: a vehicle through a tape, headless, as fast as possible, with
 * the CSV of shared/docs/interfaces.md and a summary on stdout. */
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

/* Steps of dt that make up `span`, or -1 when span is not a whole number of
 * steps (to a millionth of a step). */
static long whole_steps(double span, double dt)
{
    double n = span / dt;
    long k = lround(n);
    if (fabs(n - (double)k) > 1e-6)
        return -1;
    return k;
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
    int n = 0;
    const char *p = text;
    while (n < 3) {
        char *end;
        v[n] = strtod(p, &end);
        if (end == p || !isfinite(v[n]))
            break;
        n++;
        p = end;
        if (*p != ',')
            break;
        p++;
    }
    if (n < 2 || *p != '\0' || v[0] < 0) {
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
} run_out;

/* The event log's header (docs/constraints.md). */
#define RUN_EVENTS_HEADER "t,vehicle,x,y,z,normal_speed,material,feature,depth,force\n"

static void run_contacts(run_out *o, uint64_t n, const dyn_state *s)
{
    dyn_contact_set set;
    dyn_contacts_find(o->v, s, o->env, &set);
    const unsigned fresh = set.features & ~o->prev_features;
    o->prev_features = set.features;
    for (int k = 0; k < set.kept; k++)
        if (set.c[k].feature != DYN_FEAT_SURFACE && set.c[k].depth > o->deepest)
            o->deepest = set.c[k].depth;
    if (!fresh)
        return;
    for (int f = 0; f < DYN_FEAT_COUNT; f++) {
        if (!(fresh & (1u << f)))
            continue;
        /* The deepest kept point on that feature stands for the contact. */
        const dyn_contact *c = NULL;
        for (int k = 0; k < set.kept && !c; k++)
            if (set.c[k].feature == f)
                c = &set.c[k];
        if (!c)
            continue;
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

int cmd_run(int argc, char **argv)
{
    const char *vehicle = NULL, *tape_path = NULL, *dt_s = NULL, *integ_s = NULL,
               *dur_s = NULL, *csv_path = NULL, *every_s = NULL, *workers_s = NULL,
               *world = NULL, *quiet = NULL, *scale_s = NULL, *pin = NULL, *verbose = NULL,
               *current_s = NULL, *events_path = NULL;
    const cli_flag flags[] = {
        {"--vehicle", "F", &vehicle, "vehicle file (default: the built-in vehicles/nps_auv2.h)"},
        {"--tape", "F", &tape_path, "the tape to run (required)"},
        {"--dt", "S", &dt_s, "integration step, s (default 0.01)"},
        {"--integrator", "NAME", &integ_s, "rk4 | euler | modified-euler (default rk4)"},
        {"--duration", "S", &dur_s, "run length, s (default: the tape's end, else last event + 10)"},
        {"--csv", "F", &csv_path, "write the CSV of interfaces.md here ('-' for stdout)"},
        {"--csv-every", "S", &every_s, "CSV row interval, s, a multiple of dt (default 0.1)"},
        {"--workers", "N", &workers_s,
         "equation workers: 0 = serial, N = the six equations on N worker threads, "
         "auto = chosen from measured costs (default)"},
        {"--time-scale", "X", &scale_s,
         "0 = as fast as possible (default); X = X times real time (0.01 to 1000)"},
        {"--pin", NULL, &pin, "place the threads on cores (hwloc)"},
        {"--verbose", NULL, &verbose, "say how the run was executed and where threads ran"},
        {"--world", "W", &world,
         "open (default) | sea | pool | bay | terrain:FILE (docs/constraints.md)"},
        {"--events", "F", &events_path,
         "constrained worlds: write every contact (t, vehicle, point, normal speed, "
         "material) to this CSV"},
        {"--current", "S,DIR[,W]", &current_s,
         "ocean current: speed m/s, direction it flows toward (deg from north), "
         "optional vertical m/s (down +)"},
        {"--quiet", NULL, &quiet, "no summary on stdout"},
    };
    const char *usage = "auvsim run --vehicle F --tape F [--dt S] [--integrator rk4|euler|"
                        "modified-euler] [--duration S] [--csv F] [--csv-every S] [--workers N] "
                        "[--world W] [--events F]";
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 1, usage, flags, (int)(sizeof flags / sizeof flags[0]), pos,
                       0, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    if (!tape_path) {
        fprintf(stderr, "auvsim run: --tape F is required\n");
        cli_print_usage(stderr, usage, flags, (int)(sizeof flags / sizeof flags[0]));
        return CLI_USAGE;
    }
    double dt = 0.01, every = 0.1, duration = -1;
    if (dt_s && cli_double("--dt", dt_s, &dt))
        return CLI_USAGE;
    if (every_s && cli_double("--csv-every", every_s, &every))
        return CLI_USAGE;
    if (dur_s && cli_double("--duration", dur_s, &duration))
        return CLI_USAGE;
    if (!(dt > 0) || dt > 1.0) {
        fprintf(stderr, "auvsim run: --dt must be in (0, 1] s (got %g)\n", dt);
        return CLI_USAGE;
    }
    dyn_integrator integ = DYN_RK4;
    if (integ_s) {
        integ = dyn_integrator_find(integ_s);
        if (integ == DYN_INTEGRATOR_COUNT) {
            fprintf(stderr, "auvsim run: unknown integrator '%s' (rk4, euler, modified-euler)\n",
                    integ_s);
            return CLI_USAGE;
        }
    }
    eng_mode mode = ENG_MODE_AUTO;
    long workers = -1;
    if (workers_s && strcmp(workers_s, "auto") != 0) {
        if (cli_int("--workers", workers_s, &workers))
            return CLI_USAGE;
        if (workers > 255) {
            fprintf(stderr, "auvsim run: --workers %ld: at most 255\n", workers);
            return CLI_USAGE;
        }
        mode = workers == 0 ? ENG_MODE_SERIAL : ENG_MODE_EQUATIONS;
    }
    dyn_env env = {{0, 0, 0}};
    if (current_s && parse_current(current_s, &env) != 0)
        return CLI_USAGE;
    double scale = 0;
    if (scale_s && cli_double("--time-scale", scale_s, &scale))
        return CLI_USAGE;
    if (scale != 0 && !(scale >= 0.01 && scale <= 1000)) {
        fprintf(stderr, "auvsim run: --time-scale %g: use 0.01 to 1000, or 0\n", scale);
        return CLI_USAGE;
    }

    dyn_error err;
    static dyn_vehicle v; /* large (stations); keep it off the stack */
    if (dyn_vehicle_load_or_default(vehicle, &v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return CLI_BAD_INPUT;
    }
    /* The world: open (the textbook equations, bit for bit as before), or
     * bounded by the free surface, the pool or a sea floor. */
    static wld_world wld; /* the floor callback points at it */
    char wmsg[600];
    int wrc = wld_open(&wld, world, &v, NULL, wmsg, sizeof wmsg);
    if (wrc != 0) {
        fprintf(stderr, "auvsim run: --world: %s\n", wmsg);
        return wrc == 2 ? CLI_USAGE : CLI_BAD_INPUT;
    }
    memcpy(wld.env.current, env.current, sizeof env.current);
    env = wld.env;
    if (dt > dyn_env_max_dt(&env, integ) * (1 + 1e-12)) {
        fprintf(stderr, "auvsim run: --dt %g: the %s world's contacts need dt <= %g s with %s "
                        "(docs/constraints.md, \"No tunnelling\")\n",
                dt, wld.name, dyn_env_max_dt(&env, integ), dyn_integrator_name(integ));
        wld_close(&wld);
        return CLI_USAGE;
    }
    dyn_tape tape;
    if (dyn_tape_load(tape_path, &tape, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        wld_close(&wld);
        return CLI_BAD_INPUT;
    }
    if (duration < 0)
        duration = dyn_tape_duration(&tape);
    long nsteps = whole_steps(duration, dt);
    long nevery = whole_steps(every, dt);
    if (nsteps < 0) {
        nsteps = lround(duration / dt);
        fprintf(stderr, "auvsim run: note: the duration %g s is not a whole number of %g s "
                        "steps: running %ld steps (%g s)\n",
                duration, dt, nsteps, (double)nsteps * dt);
    }
    if (nevery <= 0) {
        fprintf(stderr, "auvsim run: --csv-every %g s is not a positive multiple of --dt %g s\n",
                every, dt);
        dyn_tape_free(&tape);
        wld_close(&wld);
        return CLI_USAGE;
    }
    const long clipped = warn_clipped(tape_path, &v, &tape);
    FILE *events = NULL;
    if (events_path) {
        events = fopen(events_path, "w");
        if (!events) {
            fprintf(stderr, "%s: cannot write: ", events_path);
            perror(NULL);
            dyn_tape_free(&tape);
            wld_close(&wld);
            return CLI_BAD_INPUT;
        }
        fputs(RUN_EVENTS_HEADER, events);
    }

    FILE *csv = NULL;
    char tmp_path[4096] = "";
    if (csv_path) {
        if (strcmp(csv_path, "-") == 0) {
            csv = stdout;
        } else {
            /* Written to a temporary file and renamed at the end, so that a
             * failed run leaves no half-written CSV under the asked name. */
            snprintf(tmp_path, sizeof tmp_path, "%s.tmp.%ld", csv_path, (long)getpid());
            csv = fopen(tmp_path, "w");
            if (!csv) {
                fprintf(stderr, "%s: cannot write: ", csv_path);
                perror(NULL);
                dyn_tape_free(&tape);
                return CLI_BAD_INPUT;
            }
        }
        fputs("t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm\n", csv);
    }

    run_out out = {csv, nevery, (uint64_t)nsteps, dt, 0, dyn_state_zero(), &v, &env, events,
                   0, {0}, 0, 0};
    dyn_state_euler(&tape.init, NULL, NULL, &out.psi_cont);
    eng_sim_def d = eng_sim_default_def();
    d.fleet.vehicle = &v;
    d.fleet.count = 1;
    d.fleet.mode = mode;
    d.fleet.workers = (int)workers;
    d.fleet.pin = pin != NULL;
    d.fleet.integrator = integ;
    d.fleet.dt = dt;
    d.fleet.env = env;
    d.init = tape.init;
    d.init_cmd = tape.init_cmd;
    d.tape = &tape;
    d.time_scale = scale;
    d.stop_at = (double)nsteps * dt;
    d.hook = run_hook;
    d.hook_user = &out;
    const double t0 = now_s();
    eng_error eerr;
    eng_sim *sim = nsteps > 0 ? eng_sim_create(&d, &eerr) : NULL;
    int failed = 0;
    char reason[600] = "", placement[700] = "";
    if (nsteps == 0) {
        run_hook(&out, 0, &tape.init);
        out.last = tape.init;
    } else if (!sim) {
        fprintf(stderr, "auvsim run: %s\n", eerr.msg);
        failed = 1;
    } else {
        eng_sim_wait(sim);
        const char *why = eng_sim_failure(sim);
        if (why[0]) {
            fprintf(stderr, "auvsim run: the simulation blew up: %s; stopped\n", why);
            failed = 1;
        }
        snprintf(reason, sizeof reason, "%s", eng_fleet_reason(eng_sim_fleet(sim)));
        snprintf(placement, sizeof placement, "%s", eng_fleet_placement(eng_sim_fleet(sim)));
        eng_sim_destroy(sim);
    }
    dyn_state s = out.last;
    const double wall = now_s() - t0;
    dyn_tape_free(&tape);
    wld_close(&wld);
    if (events && ((fflush(events) != 0) | (ferror(events) != 0) | (fclose(events) != 0))) {
        fprintf(stderr, "%s: write failed\n", events_path);
        failed = 1;
    }
    if (csv && csv != stdout) {
        int bad = fflush(csv) != 0 || ferror(csv);
        bad |= fclose(csv) != 0;
        if (failed || bad) {
            if (bad)
                fprintf(stderr, "%s: write failed\n", csv_path);
            remove(tmp_path);
            return CLI_BAD_INPUT;
        }
        if (rename(tmp_path, csv_path) != 0) {
            fprintf(stderr, "%s: cannot rename the finished CSV into place: ", csv_path);
            perror(NULL);
            remove(tmp_path);
            return CLI_BAD_INPUT;
        }
    }
    if (failed)
        return CLI_BAD_INPUT;
    if (verbose) {
        fprintf(stderr, "auvsim run: execution: %s\n", reason);
        fprintf(stderr, "auvsim run: threads: %s\n", placement);
    }
    if (!quiet) {
        double phi, theta, psi;
        dyn_state_euler(&s, &phi, &theta, &psi);
        double speed = sqrt(s.nu[0] * s.nu[0] + s.nu[1] * s.nu[1] + s.nu[2] * s.nu[2]);
        FILE *o = csv == stdout ? stderr : stdout;
        fprintf(o, "auvsim run: %s, %s, dt %g s, %ld steps, %g s simulated\n",
                v.name[0] ? v.name : "vehicle", dyn_integrator_name(integ), dt, nsteps,
                (double)nsteps * dt);
        fprintf(o, "final pose: x %.3f m, y %.3f m, z %.3f m, roll %.2f deg, pitch %.2f deg, "
                   "heading %.2f deg\n",
                s.pos[0], s.pos[1], s.pos[2], phi / DYN_DEG, theta / DYN_DEG,
                dyn_heading(&s) / DYN_DEG);
        fprintf(o, "final speed: %.4f m/s (%.3f kn), u %.4f m/s\n", speed, speed / 0.514444,
                s.nu[0]);
        fprintf(o, "wall time %.4f s, real-time factor %.0fx\n", wall,
                wall > 0 ? (double)nsteps * dt / wall : 0.0);
        fprintf(o, "execution: %s\n", reason[0] ? reason : "no steps");
        fprintf(o, "clipped commands: %ld (beyond the vehicle's actuator limits)\n", clipped);
        if (dyn_env_constrained(&env)) {
            fprintf(o, "world %s: %ld contacts (", wld.name, out.contacts);
            for (int m = 0; m < DYN_MAT_COUNT; m++)
                fprintf(o, "%s%s %ld", m ? ", " : "", dyn_material_name((dyn_material)m),
                        out.contacts_by_material[m]);
            fprintf(o, "), deepest penetration %.3f m\n", out.deepest);
        }
    }
    return CLI_OK;
}
