/* SPDX-License-Identifier: MIT
 * auvsim mission run | check: a mission file (docs/interfaces.md, section
 * Missions) flown headless by the vehicle's own autopilot, as fast as
 * possible, through the engine's fleet (the pilot runs inside its step), to
 * the CSV and the event log; exit 4 when the mission was aborted. */
#include "cli_dis.h"
#include "cli_util.h"
#include "wld.h"

#include "dyn.h"
#include "eng.h"
#include "gnc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { CLI_ABORTED = 4 };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

#define MISSION_CSV_HEADER                                                               \
    "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm,leg,psi_ref,z_ref," \
    "u_ref,xte,nav_x,nav_y,nav_z,altitude" MISSION_FX_HEADER "," MISSION_CSV_NAV_COLUMNS "\n"
/* Issue 12's columns (docs/interfaces.md): the sonar's nearest return
 * (empty when none), the faults struck and the replans so far. */
#define MISSION_FX_HEADER ",sonar_range,sonar_bearing,faults,replans"
/* issue 12: the navigator's uncertainty and current, the true current, the sensors */
#define MISSION_CSV_NAV_COLUMNS                                                           \
    "nav_sigma_x,nav_sigma_y,nav_current_n,nav_current_e,current_n,current_e,current_down," \
    "meas_depth,meas_psi,dvl_lock,dvl_u,dvl_v,dvl_w,meas_altitude,gps_x,gps_y"
#define MISSION_EVENTS_HEADER "t,kind,leg,detail\n"

typedef struct mission_opts {
    const char *path, *world, *vehicle, *csv_path, *events_path, *law_s, *nav_s;
    const char *obstacles_path; /* issue 12: --obstacles F */
    double dt, every, rate, duration, scale;
    long workers, seed;
    eng_mode mode;
    int quiet, world_given, verbose;
    cli_dis_opts dis;
} mission_opts;

/* --time-scale: wait until step n is due (t0 the wall time of step 0);
 * a stall of more than 0.2 s of wall time is given up (the reference
 * moves) rather than caught up in a burst. Sim results do not depend on it. */
static void pace(double *t0, long *n0, long n, double dt, double scale)
{
    const double due = *t0 + (double)(n - *n0) * dt / scale;
    const double now = now_s();
    if (now - due > 0.2) {
        *t0 = now;
        *n0 = n;
        return;
    }
    if (now >= due)
        return;
    struct timespec ts = {(time_t)due, (long)((due - floor(due)) * 1e9)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
        ;
}

static void csv_fx_columns(FILE *f, const gnc_pilot *p)
{
    const gnc_sonar *so = &p->fx.sonar;
    if (so->nearest >= 0)
        fprintf(f, ",%.10g,%.10g", so->r[so->nearest].range, so->r[so->nearest].bearing);
    else
        fputs(",,", f);
    int faults = 0;
    for (int i = 0; i < p->m->fx.fault_count; i++)
        faults += p->fx.fault_on[i];
    fprintf(f, ",%d,%d", faults, p->fx.replans);
}

static void csv_row(FILE *f, double t, const dyn_state *s, double psi_cont, const gnc_report *r,
                    const gnc_pilot *p)
{
    double phi, theta, psi;
    dyn_state_euler(s, &phi, &theta, &psi);
    const double psi_ref = psi_cont + atan2(sin(r->psi_ref - psi_cont), cos(r->psi_ref - psi_cont));
    fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,"
               "%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,",
            t, s->pos[0], s->pos[1], s->pos[2], phi, theta, psi_cont, s->nu[0], s->nu[1],
            s->nu[2], s->nu[3], s->nu[4], s->nu[5], s->act[0], s->act[1], s->act[2], s->act[3],
            s->act[4], r->leg, psi_ref, r->z_ref, r->u_ref, r->xte, r->nav[0], r->nav[1],
            r->nav[2]);
    if (r->has_altitude)
        fprintf(f, "%.10g", r->altitude);
    csv_fx_columns(f, p);
    const gnc_meas *m = &r->meas;
    const double *dv = m->dvl_bottom ? m->dvl_ground : m->dvl_water;
    fprintf(f, ",%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.10g,%.10g,%.10g,",
            r->nav_sigma[0], r->nav_sigma[1], r->nav_current[0], r->nav_current[1],
            r->current[0], r->current[1], r->current[2], m->depth, m->psi, m->dvl_bottom, dv[0],
            dv[1], dv[2]);
    if (m->has_altitude)
        fprintf(f, "%.10g", m->altitude);
    fputc(',', f);
    if (m->gps_valid)
        fprintf(f, "%.10g,%.10g", m->gps[0], m->gps[1]);
    else
        fputc(',', f);
    fputc('\n', f);
}

static void event_row(FILE *f, const gnc_event *e)
{
    fprintf(f, "%.10g,%s,%d,\"", e->t, e->kind, e->leg);
    for (const char *c = e->detail; *c; c++) {
        if (*c == '"')
            fputc('"', f);
        fputc(*c, f);
    }
    fputs("\"\n", f);
}

static const char MISSION_USAGE[] =
    "auvsim mission run F [--world W] [--vehicle F] [--dt S] [--csv F] [--csv-every S] "
    "[--events F] [--seed K] [--workers N] [--autopilot smc|pid] [--obstacles F] [--navigation "
    "dead-reckoning|truth|dvl|tan] [--rate HZ] [--duration S] [--time-scale X] [--dis HOST:PORT ...]\n"
    "       auvsim mission check F [--vehicle F] [--world W]";

static int parse_opts(int argc, char **argv, mission_opts *o, int run)
{
    const char *dt_s = NULL, *every_s = NULL, *rate_s = NULL, *dur_s = NULL, *workers_s = NULL,
               *seed_s = NULL, *quiet = NULL, *verbose = NULL, *scale_s = NULL;
    memset(o, 0, sizeof *o);
    const cli_flag base[] = {
        {"--world", "W", &o->world,
         "open | sea | pool | bay (default) | terrain:FILE (check: only when given)"},
        {"--vehicle", "F", &o->vehicle, "vehicle file (default: the built-in vehicles/nps_auv2.h)"},
        {"--dt", "S", &dt_s, "integration step, s (default 0.01)"},
        {"--csv", "F", &o->csv_path, "write the mission CSV of interfaces.md here ('-': stdout)"},
        {"--csv-every", "S", &every_s, "CSV row interval, s, a multiple of dt (default 0.1)"},
        {"--events", "F", &o->events_path, "write the event log (t,kind,leg,detail) here"},
        {"--seed", "K", &seed_s,
         "seed of the sensors' noise, the sonar's range noise and the particle filter "
         "(default 0)"},
        {"--workers", "N", &workers_s,
         "0 = serial, N = the six equations on N workers, auto (default)"},
        {"--autopilot", "LAW", &o->law_s, "smc | pid (default: the mission's, else smc)"},
        {"--navigation", "MODE", &o->nav_s,
         "dead-reckoning | truth | dvl | tan (default: the mission's, else dead-reckoning)"},
        {"--rate", "HZ", &rate_s, "autopilot and navigator update rate (default 10)"},
        {"--duration", "S", &dur_s,
         "stop after S s (default: max_time, else 3 x the planned time + 600 s)"},
        {"--time-scale", "X", &scale_s,
         "0 = as fast as possible (default); X = X times real time (0.01 to 1000), e.g. 1 to "
         "fly in a live DIS exercise"},
        {"--quiet", NULL, &quiet, "no summary on stdout"},
        {"--verbose", NULL, &verbose, "run: say how the DIS link was set up and what the terrain pager loaded"},
        {"--obstacles", "F", &o->obstacles_path,
         "add the obstacle lines of file F to the mission's (docs/interfaces.md)"},
    };
    /* run: the --dis options of `auvsim run` (docs/dis.md). */
    enum { NBASE = sizeof base / sizeof base[0] };
    cli_flag flags[NBASE + CLI_DIS_NFLAGS];
    memcpy(flags, base, sizeof base);
    cli_dis_flags(&o->dis, flags + NBASE);
    const int nflags = run ? NBASE + CLI_DIS_NFLAGS : NBASE;
    const char *pos[1];
    int npos;
    int rc = cli_parse(argc, argv, 2, MISSION_USAGE, flags, nflags, pos, 1, &npos);
    if (rc)
        return rc;
    if (npos != 1) {
        fprintf(stderr, "auvsim mission %s: the mission file F is required\n",
                run ? "run" : "check");
        cli_print_usage(stderr, MISSION_USAGE, flags, nflags);
        return CLI_USAGE;
    }
    o->path = pos[0];
    o->dt = 0.01, o->every = 0.1, o->rate = 10, o->duration = -1;
    o->quiet = quiet != NULL;
    o->verbose = verbose != NULL;
    if ((dt_s && cli_double("--dt", dt_s, &o->dt)) ||
        (every_s && cli_double("--csv-every", every_s, &o->every)) ||
        (rate_s && cli_double("--rate", rate_s, &o->rate)) ||
        (dur_s && cli_double("--duration", dur_s, &o->duration)) ||
        (seed_s && cli_int("--seed", seed_s, &o->seed)) ||
        (scale_s && cli_double("--time-scale", scale_s, &o->scale)))
        return CLI_USAGE;
    if (o->scale != 0 && !(o->scale >= 0.01 && o->scale <= 1000)) {
        fprintf(stderr, "auvsim mission: --time-scale %g: use 0.01 to 1000, or 0\n", o->scale);
        return CLI_USAGE;
    }
    if (!(o->dt > 0) || o->dt > 1.0) {
        fprintf(stderr, "auvsim mission: --dt must be in (0, 1] s (got %g)\n", o->dt);
        return CLI_USAGE;
    }
    if (!(o->rate >= 1 && o->rate <= 1000) || o->rate * o->dt > 1.0 + 1e-9) {
        fprintf(stderr, "auvsim mission: --rate %g Hz: use 1 to 1000 Hz, at most one update "
                        "per step\n",
                o->rate);
        return CLI_USAGE;
    }
    if (dur_s && !(o->duration > 0)) {
        fprintf(stderr, "auvsim mission: --duration must be positive\n");
        return CLI_USAGE;
    }
    if (o->law_s && gnc_law_find(o->law_s) == GNC_LAW_COUNT) {
        fprintf(stderr, "auvsim mission: --autopilot '%s': smc or pid\n", o->law_s);
        return CLI_USAGE;
    }
    if (o->nav_s && gnc_nav_mode_find(o->nav_s) == GNC_NAV_COUNT) {
        fprintf(stderr, "auvsim mission: --navigation '%s': dead-reckoning, truth, dvl or tan\n",
                o->nav_s);
        return CLI_USAGE;
    }
    if (cli_workers("auvsim mission", workers_s, &o->workers, &o->mode))
        return CLI_USAGE;
    o->world_given = o->world != NULL;
    if (!o->world)
        o->world = "bay";
    return 0;
}

/* Everything a mission run reads. */
typedef struct mission_inputs {
    dyn_vehicle v;
    wld_world wld;
    gnc_mission m;
    gnc_pilot pilot;
    int have_world, have_mission;
} mission_inputs;

static void inputs_free(mission_inputs *in)
{
    gnc_pilot_free(&in->pilot);
    if (in->have_mission)
        gnc_mission_free(&in->m);
    if (in->have_world)
        wld_close(&in->wld);
    in->have_mission = in->have_world = 0;
}

/* check without --world validates what needs no world (a run needs one). */
static int load_inputs(const char *cmd, const mission_opts *o, mission_inputs *in, int need_world)
{
    gnc_error gerr;
    if (gnc_mission_load(o->path, &in->m, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        return CLI_BAD_INPUT;
    }
    in->have_mission = 1;
    if (o->obstacles_path && gnc_obstacles_load(o->obstacles_path, &in->m.fx, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        return CLI_BAD_INPUT;
    }
    if (o->nav_s)
        in->m.nav = gnc_nav_mode_find(o->nav_s);
    if (cli_load_vehicle(cmd, o->vehicle, &in->v) != 0)
        return CLI_BAD_INPUT;
    const int lawi = o->law_s ? (int)gnc_law_find(o->law_s) : -1;
    if (!need_world) {
        if (gnc_pilot_init(&in->pilot, &in->m, &in->v, NULL, o->dt, o->rate, lawi, &gerr) != 0) {
            fprintf(stderr, "%s\n", gerr.msg);
            return CLI_BAD_INPUT;
        }
        return 0;
    }
    char wmsg[600];
    int wrc = wld_open(&in->wld, o->world, &in->v, NULL, wmsg, sizeof wmsg);
    if (wrc != 0) {
        fprintf(stderr, "%s: --world: %s\n", cmd, wmsg);
        return wrc == 2 ? CLI_USAGE : CLI_BAD_INPUT;
    }
    in->have_world = 1;
    memcpy(in->wld.env.current, in->m.current, sizeof in->m.current);
    in->wld.env.obstacles = in->m.fx.obstacle_count ? in->m.fx.obstacles : NULL;
    in->wld.env.obstacle_count = in->m.fx.obstacle_count;
    if (in->m.field.active) { /* issue 12: a current changing in time, depth and place */
        in->wld.env.current_fn = gnc_current_fn;
        in->wld.env.current_ctx = &in->m.field;
    }
    const double max_dt = dyn_env_max_dt(&in->wld.env, DYN_RK4);
    if (o->dt > max_dt * (1 + 1e-12)) {
        fprintf(stderr, "%s: --dt %g: the %s world's contacts need dt <= %g s\n", cmd, o->dt,
                in->wld.name, max_dt);
        return CLI_USAGE;
    }
    const int law = o->law_s ? (int)gnc_law_find(o->law_s) : -1;
    if (gnc_pilot_init(&in->pilot, &in->m, &in->v, &in->wld.env, o->dt, o->rate, law, &gerr) !=
            0 ||
        gnc_pilot_seed(&in->pilot, (uint64_t)o->seed, 0, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        return CLI_BAD_INPUT;
    }
    gnc_pilot_set_seed(&in->pilot, (uint64_t)o->seed);
    int warned = 0;
    for (int i = 0; i < in->m.step_count && !warned; i++)
        if (in->m.steps[i].min_altitude > 0 && !in->wld.env.floor && !in->wld.env.pool) {
            fprintf(stderr, "%s:%d: warning: min_altitude: the %s world has no floor to "
                            "measure it against: not checked\n",
                    o->path, in->m.steps[i].line, in->wld.name);
            warned = 1;
        }
    return 0;
}

static int mission_check(int argc, char **argv)
{
    mission_opts o;
    int rc = parse_opts(argc, argv, &o, 0);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    static mission_inputs in;
    memset(&in, 0, sizeof in);
    rc = load_inputs("auvsim mission check", &o, &in, o.world_given);
    if (rc == 0) {
        int items = 0, last = 0;
        for (int i = 0; i < in.m.step_count; i++)
            if (in.m.steps[i].line != last) {
                items++;
                last = in.m.steps[i].line;
            }
        printf("%s: ok: \"%s\": %d flown items, %d legs, about %.0f s planned; navigation %s, "
               "autopilot %s%s; %d obstacles, %d faults, sonar %s\n",
               o.path, in.m.name, items, in.m.step_count, in.m.planned_s,
               gnc_nav_mode_name(in.m.nav), gnc_law_name(in.pilot.ap.law),
               in.m.current_known ? ", current known" : "", in.m.fx.obstacle_count,
               in.m.fx.fault_count, in.m.fx.sonar.enabled ? "on" : "off");
    }
    inputs_free(&in);
    return rc;
}

typedef struct run_stats {
    long waypoints;
    double max_abs_xte, max_nav_err, min_alt;
    int have_alt;
    double deepest_obstacle; /* m, the deepest obstacle penetration seen */
    gnc_contact_watch contacts;
} run_stats;

/* Contacts with the mission's obstacles after a step: each one begun is a
 * `collision` event (the pilot's queue, so it keeps the log's order). */
static void note_obstacle_contacts(mission_inputs *in, const dyn_state *s, double t, run_stats *st)
{
    const double d = gnc_contact_watch_step(&st->contacts, &in->pilot, &in->v, s, &in->wld.env, t);
    if (d > st->deepest_obstacle)
        st->deepest_obstacle = d;
}

static void note_stats(run_stats *st, const dyn_state *s, const gnc_report *r)
{
    if (fabs(r->xte) > st->max_abs_xte)
        st->max_abs_xte = fabs(r->xte);
    const double ne = hypot(r->nav[0] - s->pos[0], r->nav[1] - s->pos[1]);
    if (ne > st->max_nav_err)
        st->max_nav_err = ne;
    if (r->has_altitude && (!st->have_alt || r->altitude < st->min_alt)) {
        st->min_alt = r->altitude;
        st->have_alt = 1;
    }
}

static int mission_run(int argc, char **argv)
{
    mission_opts o;
    int rc = parse_opts(argc, argv, &o, 1);
    if (rc < 0)
        return CLI_OK;
    if (rc)
        return rc;
    static mission_inputs in;
    memset(&in, 0, sizeof in);
    rc = load_inputs("auvsim mission run", &o, &in, 1);
    if (rc) {
        inputs_free(&in);
        return rc;
    }
    double every_n = o.every / o.dt;
    const long nevery = lround(every_n);
    if (nevery <= 0 || fabs(every_n - (double)nevery) > 1e-6) {
        fprintf(stderr, "auvsim mission: --csv-every %g s is not a positive multiple of --dt %g s\n",
                o.every, o.dt);
        inputs_free(&in);
        return CLI_USAGE;
    }
    double cap = o.duration;
    if (cap <= 0) {
        double mt = -1;
        for (int i = 0; i < in.m.step_count; i++)
            if (in.m.steps[i].max_time > mt)
                mt = in.m.steps[i].max_time;
        /* max_time trips an abort; the surfacing after it needs time too */
        cap = mt > 0 ? mt + 900 : 3 * in.m.planned_s + 600;
    }
    const long nmax = lround(cap / o.dt);
    cli_out csv, ev;
    if (cli_out_open(&csv, o.csv_path, MISSION_CSV_HEADER) != 0) {
        inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    if (cli_out_open(&ev, o.events_path, MISSION_EVENTS_HEADER) != 0) {
        cli_out_close(&csv, 0);
        inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    /* DIS: the vehicle an entity, as in `auvsim run` (the link only reads
     * the states: the CSV is the same with or without it). */
    net_link *dis = NULL;
    rc = cli_dis_open("auvsim mission run", &o.dis, &in.wld, &in.v, 1, in.wld.env.current,
                      o.verbose, &dis);
    if (rc) {
        cli_out_close(&csv, 0);
        cli_out_close(&ev, 0);
        inputs_free(&in);
        return rc;
    }
    const int contacts = dis && dyn_env_constrained(&in.wld.env);
    unsigned prev_features = 0;
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = &in.v;
    d.count = 1;
    d.mode = o.mode;
    d.workers = (int)o.workers;
    d.dt = o.dt;
    d.env = in.wld.env;
    d.control = gnc_fleet_control;
    d.control_ctx = &in.pilot;
    eng_error eerr;
    const double t0 = now_s();
    eng_fleet *fleet = eng_fleet_create(&d, &eerr);
    if (!fleet) {
        fprintf(stderr, "auvsim mission: %s\n", eerr.msg);
        cli_dis_close("auvsim mission run", dis);
        cli_out_close(&csv, 0);
        cli_out_close(&ev, 0);
        inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    dyn_state *s = eng_fleet_states(fleet);
    s[0] = in.m.start;
    in.pilot.floor_known = &eng_fleet_forces(fleet)[0].floor; /* the altimeter's floor */
    eng_fleet_commands(fleet)[0] = in.m.start_cmd;
    double psi_cont;
    dyn_state_euler(&s[0], NULL, NULL, &psi_cont);
    run_stats st;
    memset(&st, 0, sizeof st);
    gnc_contact_watch_init(&st.contacts);
    gnc_report rep;
    gnc_pilot_report(&in.pilot, &s[0], &rep);
    if (csv.f)
        csv_row(csv.f, 0, &s[0], psi_cont, &rep, &in.pilot);
    cli_dis_publish(dis, 0, &s[0], 1, NULL);
    wld_look_ahead(&in.wld, &s[0], 1, WLD_LOOK_AHEAD_S);
    long n = 0, pace_n = 0;
    double pace_t = t0;
    int blew = 0, capped = 0;
    while (1) {
        if (n >= nmax) {
            capped = 1;
            break;
        }
        if (o.scale > 0)
            pace(&pace_t, &pace_n, n, o.dt, o.scale);
        if (eng_fleet_step(fleet)) {
            fprintf(stderr, "auvsim mission: t = %.6g s: the simulation blew up: %s; stopped\n",
                    (double)n * o.dt, eng_fleet_frozen_reason(fleet, 0));
            blew = 1;
            const uint8_t frozen = 1;
            cli_dis_publish(dis, (double)n * o.dt, &s[0], 1, &frozen);
            break;
        }
        n++;
        if (n % WLD_LOOK_AHEAD_STEPS == 0)
            wld_look_ahead(&in.wld, &s[0], 1, WLD_LOOK_AHEAD_S);
        cli_dis_publish(dis, (double)n * o.dt, &s[0], 1, NULL);
        if (contacts) {
            dyn_contact_set set;
            const dyn_contact *fresh[DYN_FEAT_COUNT];
            const int nf = cli_contact_onsets(&in.v, &s[0], &in.wld.env, &prev_features, &set,
                                              fresh);
            cli_dis_collisions(dis, 0, (double)n * o.dt, &s[0], fresh, nf);
        }
        if (in.wld.env.obstacle_count > 0)
            note_obstacle_contacts(&in, &s[0], (double)n * o.dt, &st);
        gnc_event e;
        while (gnc_pilot_next_event(&in.pilot, &e)) {
            if (strcmp(e.kind, "waypoint_reached") == 0)
                st.waypoints++;
            if (ev.f)
                event_row(ev.f, &e);
        }
        double psi;
        dyn_state_euler(&s[0], NULL, NULL, &psi);
        psi_cont = dyn_angle_unwrap(psi_cont, psi);
        const int done = in.pilot.phase == GNC_PHASE_DONE;
        gnc_pilot_report(&in.pilot, &s[0], &rep);
        note_stats(&st, &s[0], &rep);
        if (csv.f && (n % nevery == 0 || done || n >= nmax))
            csv_row(csv.f, (double)n * o.dt, &s[0], psi_cont, &rep, &in.pilot);
        if (done)
            break;
    }
    const double wall = now_s() - t0;
    const double t_end = (double)n * o.dt;
    if (capped && !blew) {
        gnc_event e = {.t = t_end, .leg = rep.leg};
        snprintf(e.kind, sizeof e.kind, "abort");
        snprintf(e.detail, sizeof e.detail, "the mission did not finish within %g s", cap);
        if (ev.f)
            event_row(ev.f, &e);
        snprintf(in.pilot.abort_reason, sizeof in.pilot.abort_reason,
                 "the mission did not finish within %g s (--duration)", cap);
        in.pilot.aborted = 1;
    }
    if (in.pilot.events_dropped)
        fprintf(stderr, "auvsim mission: warning: %ld events dropped (queue full)\n",
                in.pilot.events_dropped);
    const dyn_state fin = s[0];
    eng_fleet_destroy(fleet);
    char pg[400];
    if (o.verbose && wld_pager_report(&in.wld, pg, sizeof pg))
        fprintf(stderr, "auvsim mission: %s\n", pg);
    int failed = blew;
    failed = cli_dis_close("auvsim mission run", dis) != 0 || failed;
    failed = cli_out_close(&ev, !failed) != 0 || failed;
    failed = cli_out_close(&csv, !failed) != 0 || failed;
    if (failed) {
        inputs_free(&in);
        return CLI_BAD_INPUT;
    }
    FILE *sf = o.csv_path && strcmp(o.csv_path, "-") == 0 ? stderr : stdout;
    if (!o.quiet) {
        fprintf(sf, "auvsim mission: \"%s\" in %s: %s at t = %.1f s (%ld waypoints reached)\n",
                in.m.name, in.wld.name, in.pilot.aborted ? "ABORTED" : "completed", t_end,
                st.waypoints);
        fprintf(sf, "final position %.1f %.1f m, depth %.2f m; navigation %s, autopilot %s; max "
                    "|xte| %.2f m, max navigation error %.2f m",
                fin.pos[0], fin.pos[1], fin.pos[2], gnc_nav_mode_name(in.m.nav),
                gnc_law_name(in.pilot.ap.law), st.max_abs_xte, st.max_nav_err);
        if (st.have_alt)
            fprintf(sf, ", min altitude %.2f m", st.min_alt);
        if (in.m.fx.obstacle_count)
            fprintf(sf, "\nobstacles %d: %ld contacts, deepest %.3f m; sonar scans %ld; replans %d",
                    in.m.fx.obstacle_count, in.pilot.fx.contacts, st.deepest_obstacle,
                    in.pilot.fx.sonar.scans, in.pilot.fx.replans);
        else if (in.pilot.fx.replans)
            fprintf(sf, "\nreplans %d", in.pilot.fx.replans);
        fprintf(sf, "\nwall time %.3f s, real-time factor %.0fx\n", wall,
                wall > 0 ? t_end / wall : 0.0);
    }
    const int aborted = in.pilot.aborted;
    if (aborted)
        fprintf(stderr, "auvsim mission: aborted: %s\n", in.pilot.abort_reason);
    inputs_free(&in);
    return aborted ? CLI_ABORTED : CLI_OK;
}

int cmd_mission(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "run") == 0)
        return mission_run(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "check") == 0)
        return mission_check(argc, argv);
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        printf("usage: %s\n", MISSION_USAGE);
        return CLI_OK;
    }
    fprintf(stderr, "usage: %s\n", MISSION_USAGE);
    return CLI_USAGE;
}
