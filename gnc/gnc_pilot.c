/* SPDX-License-Identifier: MIT
 * The pilot: one vehicle flying one mission. At its own rate it reads the
 * sensors, advances the navigator, checks the limits, runs the guidance of
 * the step being flown (line-of-sight with integral drift compensation,
 * loiter circles, surfacing) and the autopilot; between updates the
 * commands hold. Everything here is a function of the pilot's own state and
 * the true state it is given, so fleets are bit-identical at any worker
 * count (docs/autonomy.md). */
#include "gnc.h"
#include "gnc_factors.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define SURFACED_DEPTH 1.0   /* m: the depth gauge reads less: the vehicle is up */
#define U_MIN 0.5            /* m/s: the slowest a leg is flown (fin authority) */
#define U_HEADROOM 0.97      /* of the top speed: the speed loop needs some room */
#define LOS_LOOKAHEAD_L 5.0  /* hull lengths */
#define LOS_INT_GAIN 0.25    /* the integral's weight, sigma of Borhaug et al. 2008 */
#define LOITER_LOOKAHEAD 15.0 /* m */
#define AHEAD_TIME 40.0      /* s of the floor ahead an altitude leg looks at */
#define AHEAD_STEP 10.0      /* m between the looks */
#define MIN_REF_DEPTH 1.0    /* an altitude leg never asks to be shallower */
#define SURFACE_PITCH (25.0 * DYN_DEG)

static double wrap_pi(double a) { return atan2(sin(a), cos(a)); }

#define push_event gnc_pilot_event

void gnc_pilot_event(gnc_pilot *p, double t, const char *kind, int leg, const char *fmt, ...)
{
    if (p->event_count == GNC_EVENT_QUEUE) {
        p->events_dropped++;
        return;
    }
    gnc_event *e = &p->events[p->event_count++];
    e->t = t;
    snprintf(e->kind, sizeof e->kind, "%s", kind);
    e->leg = leg;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->detail, sizeof e->detail, fmt, ap);
    va_end(ap);
}

int gnc_pilot_next_event(gnc_pilot *p, gnc_event *out)
{
    if (p->event_count == 0)
        return 0;
    *out = p->events[0];
    memmove(&p->events[0], &p->events[1], (size_t)(p->event_count - 1) * sizeof p->events[0]);
    p->event_count--;
    return 1;
}

/* The floor depth at (x, y): the world's floor callback and the pool's. */
static int floor_at(const dyn_env *env, double x, double y, double *depth)
{
    int have = 0;
    double d = 0, n[3];
    int mat;
    if (env && env->floor && env->floor(env->floor_ctx, x, y, &d, n, &mat))
        have = 1;
    if (env && env->pool && (!have || env->pool_floor < d)) {
        d = env->pool_floor;
        have = 1;
    }
    *depth = d;
    return have;
}

double gnc_cross_track(double x0, double y0, double x1, double y1, double x, double y,
                       double *along_left)
{
    const double dx = x1 - x0, dy = y1 - y0, len = hypot(dx, dy);
    double ax = 1, ay = 0;
    if (len > 1e-9) {
        ax = dx / len;
        ay = dy / len;
    }
    const double ex = x - x0, ey = y - y0;
    if (along_left)
        *along_left = len - (ex * ax + ey * ay);
    /* starboard of a leg heading (ax, ay) is (-ay, ax) */
    return -ex * ay + ey * ax;
}

int gnc_pilot_init(gnc_pilot *p, const gnc_mission *m, const dyn_vehicle *v,
                   const dyn_env *env, double dt, double rate_hz, int law, gnc_error *err)
{
    memset(p, 0, sizeof *p);
    p->m = m;
    p->v = v;
    p->env = env;
    p->dt = dt;
    p->rate_hz = rate_hz > 0 ? rate_hz : 10.0;
    long every = lround(1.0 / (p->rate_hz * dt));
    p->every = every < 1 ? 1 : (uint64_t)every;
    p->step = -1;
    p->lookahead = LOS_LOOKAHEAD_L * v->p[DYN_P_L];
    p->ilos_gain = LOS_INT_GAIN;
    p->theta_surface = SURFACE_PITCH;
    const double u_top = v->act_max[DYN_ACT_RPM] * 0.012 * 2.0 * DYN_PI / 60.0;
    double dmy;
    const int has_floor = floor_at(env, 0, 0, &dmy) || (env && (env->floor || env->pool));
    for (int i = 0; i < m->step_count; i++) {
        const gnc_step *s = &m->steps[i];
        if (s->speed > U_HEADROOM * u_top) {
            snprintf(err->msg, sizeof err->msg,
                     "%s:%d: speed %g m/s is beyond what this vehicle can hold (%.3f m/s at "
                     "its RPM_MAX %g, less the autopilot's 3 %% headroom)",
                     m->path, s->line, s->speed, U_HEADROOM * u_top, v->act_max[DYN_ACT_RPM]);
            return -1;
        }
        if (s->speed < U_MIN) {
            snprintf(err->msg, sizeof err->msg,
                     "%s:%d: speed %g m/s is below %g m/s, where the fins still steer", m->path,
                     s->line, s->speed, U_MIN);
            return -1;
        }
        if (s->altitude_mode && env && !has_floor) {
            snprintf(err->msg, sizeof err->msg,
                     "%s:%d: an altitude leg needs a world with a floor (bay, pool, "
                     "terrain:FILE); this world has none",
                     m->path, s->line);
            return -1;
        }
    }
    const gnc_law l = law >= 0 && law < GNC_LAW_COUNT ? (gnc_law)law : m->law;
    const double U0 = m->step_count ? m->steps[0].speed : 1.5;
    if (gnc_autopilot_init(&p->ap, v, l, U0, err) != 0)
        return -1;
    double cur0[3] = {0, 0, 0};
    if (m->field.active)
        gnc_current_eval(&m->field, 0, m->start.pos, 1, cur0);
    else if (m->current_known)
        memcpy(cur0, m->current, sizeof cur0);
    gnc_nav_init(&p->nav, m->nav, m->start.pos, m->field.active || m->current_known ? cur0 : NULL);
    if (gnc_pilot_seed(p, 0, 0, err) != 0)
        return -1;
    double phi, th, psi;
    dyn_state_euler(&m->start, &phi, &th, &psi);
    p->ref.psi = psi;
    p->ref.z = m->start.pos[2];
    p->ref.u = U0;
    gnc_fx_init(p);
    return 0;
}

int gnc_pilot_seed(gnc_pilot *p, uint64_t seed, int vehicle, gnc_error *err)
{
    gnc_sensors_init(&p->sensors, &p->m->sensors, seed, vehicle);
    if (p->nav.mode != GNC_NAV_DVL && p->nav.mode != GNC_NAV_TAN)
        return 0;
    if (gnc_nav_filter_init(&p->nav, &p->m->navcfg, &p->m->sensors, seed, vehicle) != 0) {
        snprintf(err->msg, sizeof err->msg, "%s: navigation: out of memory for %d particles",
                 p->m->path, p->m->navcfg.particles);
        return -1;
    }
    return 0;
}

void gnc_pilot_free(gnc_pilot *p) { gnc_nav_free(&p->nav); }

/* ------------------------------------------------------------------------
 * Steps
 * ---------------------------------------------------------------------- */

static const gnc_step *cur(const gnc_pilot *p)
{
    const gnc_step *fx = gnc_fx_current(p); /* a detour or the emergency return */
    if (fx)
        return fx;
    return p->step >= 0 && p->step < p->m->step_count ? &p->m->steps[p->step] : NULL;
}

static void begin_step(gnc_pilot *p, int idx, double t)
{
    const gnc_step *prev = cur(p);
    p->step = idx;
    p->t_step = t;
    p->tot_warned = 0;
    const gnc_step *s = cur(p);
    if (!s)
        return;
    if (s->kind == GNC_STEP_GOTO) {
        /* Carry the drift the integral learnt across to the new leg's
         * normal (the part of it the old leg could see). */
        if (prev && prev->kind == GNC_STEP_GOTO) {
            const double a0 = atan2(prev->y1 - prev->y0, prev->x1 - prev->x0);
            const double a1 = atan2(s->y1 - s->y0, s->x1 - s->x0);
            p->ilos_int *= cos(a1 - a0);
        } else {
            p->ilos_int = 0;
        }
        p->line[0] = s->x0;
        p->line[1] = s->y0;
        p->line[2] = s->x1;
        p->line[3] = s->y1;
        p->have_line = 1;
        char vert[48];
        if (s->altitude_mode)
            snprintf(vert, sizeof vert, "altitude %g m", s->alt);
        else
            snprintf(vert, sizeof vert, "depth %g m", s->z);
        char tot[48] = "";
        if (s->time >= 0)
            snprintf(tot, sizeof tot, ", time on top %g s", s->time);
        push_event(p, t, "leg_begun", s->line, "goto %g %g at %s, %g m/s%s", s->x1, s->y1, vert,
                   s->speed, tot);
    } else if (s->kind == GNC_STEP_LOITER) {
        p->have_line = 0; /* the circle is the path now; a surface after it has no line */
        push_event(p, t, "leg_begun", s->line, "loiter %g s on a %g m circle about %g %g",
                   s->seconds, s->loiter_radius, s->x1, s->y1);
    } else if (s->kind == GNC_STEP_FIX) {
        p->fix_since = -1;
        p->fix_count0 = p->nav.gps_fixes;
        push_event(p, t, "leg_begun", s->line, "gps fix: %g s at the surface", s->seconds);
    } else {
        push_event(p, t, "leg_begun", s->line, "surface");
    }
}

static void finish(gnc_pilot *p, double t, const char *detail)
{
    p->phase = GNC_PHASE_DONE;
    p->ref.stop = 1;
    const gnc_step *s = cur(p);
    push_event(p, t, "done", s ? s->line : 0, "%s", detail);
}

static void next_step(gnc_pilot *p, double t)
{
    if (p->step + 1 >= p->m->step_count) {
        finish(p, t, "mission complete");
        return;
    }
    begin_step(p, p->step + 1, t);
}

/* The depth an altitude leg asks for: `alt` above the floor on the chart
 * under the estimate, and above the floor ahead (AHEAD_TIME s at the leg's
 * speed) less what the vehicle can climb on the way there at half its
 * design pitch, so that a wall ahead is climbed in time; never deeper than
 * the altimeter allows under the vehicle. */
static double altitude_ref(const gnc_pilot *p, const gnc_step *s, double psi)
{
    const double reach = s->speed * AHEAD_TIME;
    const double climb = 0.5 * tan(p->ap.d.theta_max);
    double z = INFINITY, d;
    for (double r = 0; r <= reach + 1e-9; r += AHEAD_STEP)
        if (floor_at(p->env, p->nav.pos[0] + r * cos(psi), p->nav.pos[1] + r * sin(psi), &d) &&
            d - s->alt + r * climb < z)
            z = d - s->alt + r * climb;
    if (p->meas.has_altitude) {
        const double z_alt = p->meas.depth + p->meas.altitude - s->alt;
        if (z_alt < z)
            z = z_alt;
    }
    if (s->max_depth > 0 && z > s->max_depth - 2.0)
        z = s->max_depth - 2.0;
    if (!(z >= MIN_REF_DEPTH))
        z = MIN_REF_DEPTH;
    return z;
}

static double vertical_ref(const gnc_pilot *p, const gnc_step *s, double psi)
{
    return s->altitude_mode ? altitude_ref(p, s, psi) : s->z;
}

/* Time on top: the speed that arrives at s->time, within the vehicle's
 * range; one event when the range does not allow it. */
static double leg_speed(gnc_pilot *p, const gnc_step *s, double t)
{
    if (s->time < 0)
        return s->speed;
    const double u_top = U_HEADROOM * p->ap.d.u_max;
    const double left = p->along_left > 0 ? p->along_left : 0;
    const double remain = s->time - t;
    double u = remain > 0 ? left / remain : INFINITY;
    if (u > u_top || u < U_MIN) {
        if (!p->tot_warned) {
            p->tot_warned = 1;
            const double lim = u > u_top ? u_top : U_MIN;
            const double eta = t + left / lim;
            push_event(p, t, "time_on_top", s->line,
                       "cannot arrive at %g s: needs %.3f m/s, the vehicle's range is %.2f to "
                       "%.3f m/s; arriving at about %.0f s",
                       s->time, remain > 0 ? left / remain : INFINITY, U_MIN, u_top, eta);
        }
        u = u > u_top ? u_top : U_MIN;
    }
    return u;
}

/* Integral line-of-sight (Borhaug, Pavlov & Pettersen 2008):
 * psi_d = alpha - atan((e + k y_int) / D), y_int_dot = D e / ((e + k y_int)^2 + D^2). */
static void guide_goto(gnc_pilot *p, const gnc_step *s, double t, double h)
{
    const double x = p->nav.pos[0], y = p->nav.pos[1];
    const double e = gnc_cross_track(s->x0, s->y0, s->x1, s->y1, x, y, &p->along_left);
    p->xte_est = e;
    const double dist = hypot(s->x1 - x, s->y1 - y);
    if (dist < s->radius || p->along_left < 0) {
        if (gnc_fx_current(p)) { /* a detour's or the return's leg: the replanner's */
            gnc_fx_leg_reached(p, t);
            return;
        }
        char timing[80] = "";
        if (s->time >= 0)
            snprintf(timing, sizeof timing, ", time on top %g s (%+.1f s)", s->time, t - s->time);
        push_event(p, t, "waypoint_reached", s->line, "%g %g, %.1f m from it (estimate)%s%s",
                   s->x1, s->y1, dist, dist < s->radius ? "" : ", passed abeam", timing);
        gnc_fx_leg_reached(p, t);
        next_step(p, t);
        return;
    }
    const double D = p->lookahead;
    const double alpha = atan2(s->y1 - s->y0, s->x1 - s->x0);
    const double ee = e + p->ilos_gain * p->ilos_int;
    /* Integrate near the line only (no windup on capture), and not while
     * the pilot flies by hand (what it would learn is the pilot's). */
    if (fabs(e) < 0.25 * D && !p->manual)
        p->ilos_int += h * D * e / (ee * ee + D * D);
    p->ref.psi = wrap_pi(alpha - atan((e + p->ilos_gain * p->ilos_int) / D));
    p->ref.r = 0;
    p->ref.u = leg_speed(p, s, t);
    p->ref.z = vertical_ref(p, s, p->meas.psi);
    p->ref.theta_max = 0;
}

/* Loiter: a clockwise circle about the centre, heading tangent plus a
 * line-of-sight correction of the radial error. */
static void guide_loiter(gnc_pilot *p, const gnc_step *s, double t)
{
    if (t - p->t_step >= s->seconds) {
        push_event(p, t, "waypoint_reached", s->line, "loitered %g s", s->seconds);
        next_step(p, t);
        return;
    }
    const double dx = p->nav.pos[0] - s->x1, dy = p->nav.pos[1] - s->y1;
    const double r = hypot(dx, dy), ang = atan2(dy, dx);
    const double er = r - s->loiter_radius;
    p->xte_est = -er;
    p->along_left = 0;
    p->ref.psi = wrap_pi(ang + DYN_PI / 2 + atan(er / LOITER_LOOKAHEAD));
    p->ref.u = s->speed;
    p->ref.r = r > 0.5 * s->loiter_radius ? s->speed / s->loiter_radius : 0;
    p->ref.z = vertical_ref(p, s, p->meas.psi);
    p->ref.theta_max = 0;
}

/* Surfacing (the surface item and an abort): hold the heading, keep way on
 * for the planes, climb at up to SURFACE_PITCH. */
static int guide_surface(gnc_pilot *p, double t, int line)
{
    if (p->meas.depth < SURFACED_DEPTH) {
        push_event(p, t, "surfaced", line, "depth %.2f m", p->meas.depth);
        return 1;
    }
    p->ref.z = 0;
    p->ref.r = 0;
    p->ref.theta_max = p->theta_surface;
    if (p->ref.u < 1.0)
        p->ref.u = 1.0;
    return 0;
}

/* gps_fix (issue 12): rise as for surfacing, hold the heading at the
 * surface with way on for `seconds` (GPS fixes reach the navigator while the
 * antenna is out of the water), then go on with the next item. */
static void guide_fix(gnc_pilot *p, const gnc_step *s, double t)
{
    p->ref.z = 0;
    p->ref.r = 0;
    p->ref.theta_max = p->theta_surface;
    p->ref.u = s->speed < 1.0 ? 1.0 : s->speed;
    if (p->meas.depth >= SURFACED_DEPTH && p->fix_since < 0)
        return;
    if (p->fix_since < 0)
        p->fix_since = t;
    if (t - p->fix_since >= s->seconds) {
        push_event(p, t, "waypoint_reached", s->line,
                   "gps fix: %ld fixes in %g s at the surface, navigation sigma %.1f m",
                   p->nav.gps_fixes - p->fix_count0, s->seconds,
                   hypot(p->nav.sigma_xy[0], p->nav.sigma_xy[1]));
        next_step(p, t);
    }
}

static void abort_mission(gnc_pilot *p, double t, int line, const char *reason)
{
    snprintf(p->abort_reason, sizeof p->abort_reason, "%s", reason);
    push_event(p, t, "limit_tripped", line, "%s", reason);
    push_event(p, t, "abort", line, "surfacing: %s", reason);
    p->phase = GNC_PHASE_ABORTING;
    p->aborted = 1;
    p->ref.psi = p->meas.psi;
}

static void check_limits(gnc_pilot *p, const dyn_state *s, double t)
{
    const gnc_step *st = cur(p);
    if (!st)
        return;
    char why[200];
    why[0] = '\0';
    if (st->min_altitude > 0 && p->meas.has_altitude && p->meas.altitude < st->min_altitude)
        snprintf(why, sizeof why, "min_altitude %g m: altitude %.2f m at %.1f %.1f, depth %.2f m",
                 st->min_altitude, p->meas.altitude, s->pos[0], s->pos[1], s->pos[2]);
    else if (st->max_depth > 0 && p->meas.depth > st->max_depth)
        snprintf(why, sizeof why, "max_depth %g m: depth %.2f m at %.1f %.1f", st->max_depth,
                 p->meas.depth, s->pos[0], s->pos[1]);
    else if (st->max_time > 0 && t > st->max_time)
        snprintf(why, sizeof why, "max_time %g s: mission time %.1f s", st->max_time, t);
    if (why[0])
        abort_mission(p, t, st->line, why);
}

/* A fin command as a tape can carry it: tapes write angles in degrees and
 * read them back as deg * DYN_DEG, which reaches most doubles but not all.
 * A value that is its own round trip (r / DEG * DEG == r) is written and
 * read exactly, so a recording of an autopilot's flight (pilot --mission
 * --record) replays it bit for bit. The change is an ulp or two: far
 * below any servo's resolution. */
static double tape_angle(double r)
{
    for (int i = 0; i < 4; i++) {
        const double q = r / DYN_DEG * DYN_DEG;
        if (q == r)
            break;
        r = q;
    }
    return r;
}

/* The faults' effects on the commands (gnc_factors.c), then the fins at
 * the resolution a tape carries, whoever commanded them. */
static void actuate(gnc_pilot *p, dyn_command *cmd)
{
    gnc_fx_actuate(p, cmd);
    for (int k = 0; k < DYN_ACT_RPM; k++)
        cmd->act[k] = tape_angle(cmd->act[k]);
}

/* The terrain-aided filter's losses and recoveries as events
 * (docs/autonomy.md, "Divergence"). */
static void nav_events(gnc_pilot *p, double t)
{
    gnc_nav *n = &p->nav;
    const gnc_step *st = cur(p);
    const int leg = st ? st->line : 0; /* the leg being flown when it happened */
    if (n->tan_event == 1)
        gnc_pilot_event(p, t, "nav_diverged", leg,
                        "tan: the ranges fit no particle (best %.1f sigma^2 a range): particles "
                        "spread again %.0f m (1-sigma) about the estimate",
                        n->tan_event_chi2, n->tan_event_sigma);
    else if (n->tan_event == 2)
        gnc_pilot_event(p, t, "nav_recovered", leg,
                        "tan: the ranges fit again (%.1f sigma^2 a range), sigma %.1f m",
                        n->tan_event_chi2, n->tan_event_sigma);
    n->tan_event = 0;
}

void gnc_pilot_control(gnc_pilot *p, uint64_t n, const dyn_state *s, dyn_command *cmd)
{
    if (p->updates == 0)
        p->n0 = n; /* mission time counts from the first call */
    if ((n - p->n0) % p->every != 0)
        return; /* zero-order hold */
    const double t = (double)(n - p->n0) * p->dt;
    const double h = p->updates ? (double)p->every * p->dt : 0.0;
    p->updates++;
    p->sensors.floor_known = p->floor_known; /* the altimeter's shared sample */
    gnc_sensors_sample(&p->sensors, t, (double)n * p->dt, s, p->env, &p->meas);
    gnc_fx_sense(p, s, t, h); /* faults, the sonar, detours (gnc_factors.c) */
    if (p->nav.mode == GNC_NAV_DVL || p->nav.mode == GNC_NAV_TAN) {
        gnc_nav_filter_update(&p->nav, &p->meas, p->env);
        nav_events(p, t);
    } else {
        if (p->m->field.active) /* the parts of the field the mission says are known */
            gnc_current_eval(&p->m->field, t, p->nav.pos, 1, p->nav.current);
        gnc_nav_predict(&p->nav, &p->meas, s->pos, h);
    }
    if (p->phase == GNC_PHASE_DONE) {
        if (!p->manual)
            memset(cmd, 0, sizeof *cmd);
        actuate(p, cmd);
        return;
    }
    if (p->phase == GNC_PHASE_RUNNING) {
        check_limits(p, s, t);
        if (p->phase == GNC_PHASE_RUNNING && p->step < 0)
            begin_step(p, 0, t);
    }
    if (p->phase == GNC_PHASE_RUNNING) {
        const gnc_step *st = cur(p);
        if (st->kind == GNC_STEP_GOTO)
            guide_goto(p, st, t, h);
        else if (st->kind == GNC_STEP_LOITER)
            guide_loiter(p, st, t);
        else if (st->kind == GNC_STEP_FIX)
            guide_fix(p, st, t);
        if (p->phase == GNC_PHASE_RUNNING && (st = cur(p))->kind == GNC_STEP_SURFACE &&
            guide_surface(p, t, st->line))
            finish(p, t, "mission complete: surfaced");
    } else if (p->phase == GNC_PHASE_ABORTING) {
        const gnc_step *st = cur(p);
        if (p->fx.returning)
            guide_goto(p, st, t, h); /* the emergency plan's way home */
        else if (guide_surface(p, t, st ? st->line : 0)) {
            char d[260];
            snprintf(d, sizeof d, "aborted: %s", p->abort_reason);
            finish(p, t, d);
        }
    }
    gnc_fx_guide(p, t, h);
    if (p->manual) {
        actuate(p, cmd);
        return;
    }
    if (p->phase == GNC_PHASE_DONE) {
        memset(cmd, 0, sizeof *cmd);
        actuate(p, cmd);
        return;
    }
    gnc_autopilot_update(&p->ap, &p->meas, &p->ref, h > 0 ? h : (double)p->every * p->dt, cmd);
    actuate(p, cmd);
}

void gnc_pilot_report(const gnc_pilot *p, const dyn_state *s, gnc_report *r)
{
    memset(r, 0, sizeof *r);
    const gnc_step *st = cur(p);
    r->leg = st ? st->line : 0;
    r->psi_ref = p->ref.psi;
    r->z_ref = p->ref.z;
    r->u_ref = p->ref.stop ? 0 : p->ref.u;
    if (st && st->kind == GNC_STEP_LOITER)
        r->xte = st->loiter_radius - hypot(s->pos[0] - st->x1, s->pos[1] - st->y1);
    else if (p->have_line)
        r->xte = gnc_cross_track(p->line[0], p->line[1], p->line[2], p->line[3], s->pos[0],
                                 s->pos[1], NULL);
    memcpy(r->nav, p->nav.pos, sizeof r->nav);
    if (p->nav.mode == GNC_NAV_DVL || p->nav.mode == GNC_NAV_TAN) {
        r->nav_sigma[0] = p->nav.sigma_xy[0];
        r->nav_sigma[1] = p->nav.sigma_xy[1];
    } else {
        r->nav_sigma[0] = r->nav_sigma[1] = sqrt(p->nav.var_xy);
    }
    r->nav_current[0] = p->nav.current[0];
    r->nav_current[1] = p->nav.current[1];
    /* at the last update's time (the field changes over minutes) */
    dyn_env_current_at(p->env, (double)p->n0 * p->dt + p->meas.t, s->pos, r->current);
    r->meas = p->meas;
    double d;
    if (floor_at(p->env, s->pos[0], s->pos[1], &d)) {
        r->has_altitude = 1;
        r->altitude = d - s->pos[2];
    }
}

void gnc_pilot_set_manual(gnc_pilot *p, uint64_t n, int manual)
{
    manual = manual != 0;
    if (manual == p->manual)
        return;
    const double t = p->updates ? (double)(n - p->n0) * p->dt : 0.0;
    const gnc_step *st = cur(p);
    const int line = st ? st->line : 0;
    p->manual = manual;
    if (manual) {
        push_event(p, t, "take_over", line, "the pilot flies by hand; the autopilot stands by");
    } else {
        p->ap.int_psi = p->ap.int_z = 0;
        push_event(p, t, "hand_back", line, "the autopilot flies again, %s",
                   p->phase == GNC_PHASE_RUNNING    ? "on the current leg"
                   : p->phase == GNC_PHASE_ABORTING ? "surfacing (aborting)"
                                                    : "mission done: all stop");
    }
}

void gnc_fleet_control(void *ctx, int vehicle, uint64_t n, const dyn_state *s,
                       dyn_command *cmd)
{
    gnc_pilot *pilots = ctx;
    gnc_pilot_control(&pilots[vehicle], n, s, cmd);
}
