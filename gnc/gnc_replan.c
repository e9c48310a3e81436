/* SPDX-License-Identifier: MIT
 * The replanner (thesis VIII.B.3: "regenerate waypoints based upon newly
 * available information, e.g. unplanned obstacles, vehicle emergency"):
 *   - a detour round what the sonar sees on the leg being flown: the
 *     returns in the leg's corridor ahead at the leg's depth are a threat;
 *     the returns about them give the object's extent across the leg and
 *     along it (its hidden far side is taken to be as deep as it is wide);
 *     the vehicle passes it on the side that needs the smaller offset, at
 *     `clearance` from what was seen, and rejoins the leg beyond it;
 *   - the emergency plan on a fault the vehicle cannot fly through:
 *     surface where it is, or fly back to the start at the depth in force
 *     and surface there (`emergency surface|return`).
 * Each replan is a `replan` event. Only the vehicle's own estimates are
 * read (the returns as the navigator places them), never the truth. */
#include "gnc_factors.h"

#include <math.h>
#include <string.h>

#define VERTICAL_BAND 3.0 /* m: returns this far above or below the path are in its way */
#define HULL_HALF 0.5     /* m: the vehicle's half-width and more */
#define MAX_STEP_REPLANS 6 /* detours per mission step before the replanner gives up */
#define CHART_TOL 2.0     /* m: a return this close to the charted floor or pool is the chart's */

/* A return on the chart the vehicle carries (the world's floor, the pool's
 * walls and floor) is known ground, not an unplanned obstacle: the
 * altitude legs and the limits deal with it. */
static int charted(const dyn_env *env, const double pt[3])
{
    double d, n[3];
    int mat;
    if (env->floor && env->floor(env->floor_ctx, pt[0], pt[1], &d, n, &mat) &&
        pt[2] > d - CHART_TOL)
        return 1;
    if (env->pool &&
        (pt[0] < env->pool_min[0] + CHART_TOL || pt[0] > env->pool_max[0] - CHART_TOL ||
         pt[1] < env->pool_min[1] + CHART_TOL || pt[1] > env->pool_max[1] - CHART_TOL ||
         pt[2] > env->pool_floor - CHART_TOL))
        return 1;
    return 0;
}

/* A return that stands in the way of a path at depth z. */
static int in_band(const gnc_pilot *p, const gnc_sonar_return *r)
{
    return r->hit && fabs(r->point[2] - p->ref.z) <= VERTICAL_BAND && !charted(p->env, r->point);
}

const gnc_step *gnc_fx_current(const gnc_pilot *p)
{
    if (p->fx.returning)
        return &p->fx.ret;
    if (p->fx.detour_count > 0)
        return &p->fx.detour[p->fx.detour_idx];
    return NULL;
}

static void begin_leg(gnc_pilot *p, const gnc_step *s, double t, const char *what)
{
    p->line[0] = s->x0;
    p->line[1] = s->y0;
    p->line[2] = s->x1;
    p->line[3] = s->y1;
    p->have_line = 1;
    p->t_step = t;
    gnc_pilot_event(p, t, "leg_begun", s->line, "%s: goto %.1f %.1f, %g m/s", what, s->x1, s->y1,
                    s->speed);
}

int gnc_fx_leg_reached(gnc_pilot *p, double t)
{
    gnc_pilot_factors *x = &p->fx;
    if (x->returning) {
        x->returning = 0;
        gnc_pilot_event(p, t, "replan", x->ret.line, "back at the start %.1f %.1f: surfacing",
                        x->ret.x1, x->ret.y1);
        p->ref.psi = p->meas.psi;
        return 1;
    }
    if (x->detour_count > 0) {
        if (++x->detour_idx < x->detour_count) {
            char what[48];
            snprintf(what, sizeof what, "detour %d/%d", x->detour_idx + 1, x->detour_count);
            begin_leg(p, &x->detour[x->detour_idx], t, what);
            return 1;
        }
        x->detour_count = x->detour_idx = 0;
        x->seen_count = x->seen_next = 0;
        const gnc_step *s = &p->m->steps[p->step];
        p->line[0] = s->x0;
        p->line[1] = s->y0;
        p->line[2] = s->x1;
        p->line[3] = s->y1;
        gnc_pilot_event(p, t, "replan", s->line, "detour flown: rejoined the leg to %g %g",
                        s->x1, s->y1);
        return 1;
    }
    x->step_replans = 0;
    x->seen_count = x->seen_next = 0;
    return 0;
}

/* Leg coordinates: along from (x0, y0) and across (+ starboard). */
typedef struct leg_frame {
    double x0, y0, ax, ay, len;
} leg_frame;

static leg_frame frame_of(const gnc_step *s)
{
    leg_frame f = {s->x0, s->y0, 1, 0, hypot(s->x1 - s->x0, s->y1 - s->y0)};
    if (f.len > 1e-9) {
        f.ax = (s->x1 - s->x0) / f.len;
        f.ay = (s->y1 - s->y0) / f.len;
    }
    return f;
}

static void to_leg(const leg_frame *f, double x, double y, double *a, double *e)
{
    const double ex = x - f->x0, ey = y - f->y0;
    *a = ex * f->ax + ey * f->ay;
    *e = -ex * f->ay + ey * f->ax;
}

static void from_leg(const leg_frame *f, double a, double e, double *x, double *y)
{
    *x = f->x0 + a * f->ax - e * f->ay;
    *y = f->y0 + a * f->ay + e * f->ax;
}

/* Remember the returns that stand in the way (uncharted, in the path's
 * depth band): the extent of an object is seen over several scans. */
static void remember(gnc_pilot *p)
{
    gnc_pilot_factors *x = &p->fx;
    const gnc_sonar *so = &x->sonar;
    for (int k = 0; k < so->count; k++) {
        if (!in_band(p, &so->r[k]))
            continue;
        memcpy(x->seen[x->seen_next], so->r[k].point, sizeof x->seen[0]);
        x->seen_next = (x->seen_next + 1) % GNC_SEEN_MAX;
        if (x->seen_count < GNC_SEEN_MAX)
            x->seen_count++;
    }
}

/* Does point pt lie in the corridor of the segment (x0, y0) -> (x1, y1)
 * from `from` m along it to its end? */
static int on_segment(double x0, double y0, double x1, double y1, double from, double half,
                      const double pt[3])
{
    gnc_step tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.x0 = x0;
    tmp.y0 = y0;
    tmp.x1 = x1;
    tmp.y1 = y1;
    const leg_frame f = frame_of(&tmp);
    double a, e;
    to_leg(&f, pt[0], pt[1], &a, &e);
    return a > from && a < f.len + half && fabs(e) < half;
}

/* The path still to fly on this mission step: the leg being flown from the
 * vehicle on, the detour's later legs, the mission leg from the rejoin. */
static int path_threatened(const gnc_pilot *p, const double pt[3], double half)
{
    const gnc_pilot_factors *x = &p->fx;
    const gnc_step *orig = &p->m->steps[p->step];
    const gnc_step *leg = x->detour_count ? &x->detour[x->detour_idx] : orig;
    const leg_frame lf = frame_of(leg);
    double a_now, e_now;
    to_leg(&lf, p->nav.pos[0], p->nav.pos[1], &a_now, &e_now);
    if (on_segment(leg->x0, leg->y0, leg->x1, leg->y1, a_now, half, pt))
        return 1;
    if (!x->detour_count)
        return 0;
    for (int i = x->detour_idx + 1; i < x->detour_count; i++)
        if (on_segment(x->detour[i].x0, x->detour[i].y0, x->detour[i].x1, x->detour[i].y1, 0,
                       half, pt))
            return 1;
    const gnc_step *last = &x->detour[x->detour_count - 1];
    return on_segment(last->x1, last->y1, orig->x1, orig->y1, 0, half, pt);
}

void gnc_replan_obstacles(gnc_pilot *p, double t)
{
    gnc_pilot_factors *x = &p->fx;
    if (x->emergency || x->returning || p->step < 0 || p->step >= p->m->step_count)
        return;
    const gnc_step *orig = &p->m->steps[p->step];
    if (orig->kind != GNC_STEP_GOTO)
        return;
    remember(p);
    const double clear = p->m->fx.clearance;
    const double corridor = 0.5 * clear + HULL_HALF;
    int threat = 0;
    for (int k = 0; k < x->seen_count && !threat; k++)
        threat = path_threatened(p, x->seen[k], corridor);
    if (!threat)
        return;
    if (x->step_replans >= MAX_STEP_REPLANS) {
        if (x->step_replans++ == MAX_STEP_REPLANS)
            gnc_pilot_event(p, t, "replan", orig->line,
                            "no detour: %d detours on this leg already; flying on",
                            MAX_STEP_REPLANS);
        return;
    }
    /* The object's extent in the mission leg's frame (the detour rejoins
     * it), from everything seen in the way that is not behind the vehicle. */
    const leg_frame of = frame_of(orig);
    double a_min = INFINITY, a_max = -INFINITY, e_min = INFINITY, e_max = -INFINITY;
    double ao_now, eo_now;
    to_leg(&of, p->nav.pos[0], p->nav.pos[1], &ao_now, &eo_now);
    int seen = 0;
    for (int k = 0; k < x->seen_count; k++) {
        double a, e;
        to_leg(&of, x->seen[k][0], x->seen[k][1], &a, &e);
        if (a < ao_now - clear)
            continue;
        seen++;
        a_min = a < a_min ? a : a_min;
        a_max = a > a_max ? a : a_max;
        e_min = e < e_min ? e : e_min;
        e_max = e > e_max ? e : e_max;
    }
    if (!seen)
        return;
    const double port = e_min - clear, stbd = e_max + clear;
    int side = fabs(port) < fabs(stbd) ? -1 : 1;
    if (x->detour_count)
        side = x->detour_side; /* keep to the side already taken */
    const double off = side < 0 ? port : stbd;
    const double width = e_max - e_min > 2 ? e_max - e_min : 2;
    const double far = a_max + width;
    double a1 = a_min - clear, a2 = far + clear, a3 = far + 2 * clear;
    if (a1 < ao_now + 5)
        a1 = ao_now + 5;
    if (a2 < a1 + 5)
        a2 = a1 + 5;
    if (a3 < a2 + 5)
        a3 = a2 + 5;
    if (a3 >= of.len) {
        /* The object is by the waypoint: pass it and go straight there. */
        a3 = of.len;
        if (a2 > of.len)
            a2 = of.len;
    }
    const int n = 3;
    double pts[3][2];
    from_leg(&of, a1, off, &pts[0][0], &pts[0][1]);
    from_leg(&of, a2, off, &pts[1][0], &pts[1][1]);
    from_leg(&of, a3, 0, &pts[2][0], &pts[2][1]);
    double px = p->nav.pos[0], py = p->nav.pos[1];
    for (int i = 0; i < n; i++) {
        gnc_step *d = &x->detour[i];
        *d = *orig;
        d->x0 = px;
        d->y0 = py;
        d->x1 = pts[i][0];
        d->y1 = pts[i][1];
        d->time = -1;
        if (d->radius > 0.5 * clear)
            d->radius = 0.5 * clear;
        px = d->x1;
        py = d->y1;
    }
    x->detour_count = n;
    x->detour_idx = 0;
    x->detour_side = side;
    x->replans++;
    x->step_replans++;
    gnc_pilot_event(p, t, "replan", orig->line,
                    "detour: returns %.0f m ahead, %.1f..%.1f m across; %s %.1f m off via "
                    "%.1f %.1f, %.1f %.1f; rejoin %.1f %.1f",
                    a_min - ao_now, e_min, e_max, side < 0 ? "port" : "starboard", fabs(off),
                    pts[0][0], pts[0][1], pts[1][0], pts[1][1], pts[2][0], pts[2][1]);
    begin_leg(p, &x->detour[0], t, "detour 1/3");
}

void gnc_replan_emergency(gnc_pilot *p, double t, const char *reason)
{
    gnc_pilot_factors *x = &p->fx;
    const gnc_step *st = p->step >= 0 && p->step < p->m->step_count ? &p->m->steps[p->step]
                                                                      : NULL;
    const int line = st ? st->line : 0;
    snprintf(p->abort_reason, sizeof p->abort_reason, "%s", reason);
    x->detour_count = x->detour_idx = 0;
    p->phase = GNC_PHASE_ABORTING;
    p->aborted = 1;
    p->ref.psi = p->meas.psi;
    const int can_return = p->m->fx.emergency == GNC_EMERGENCY_RETURN &&
                           !(x->jammed & (1u << DYN_ACT_RUDDER)) && x->rpm_limit > 0 &&
                           !(x->sensor.dropout & GNC_SENSOR_COMPASS);
    if (can_return) {
        gnc_step *r = &x->ret;
        if (st)
            *r = *st;
        else
            memset(r, 0, sizeof *r);
        r->kind = GNC_STEP_GOTO;
        r->line = p->m->fx.emergency_line ? p->m->fx.emergency_line : line;
        r->x0 = p->nav.pos[0];
        r->y0 = p->nav.pos[1];
        r->x1 = p->m->start.pos[0];
        r->y1 = p->m->start.pos[1];
        r->altitude_mode = 0;
        r->z = p->ref.z;
        r->time = -1;
        if (r->speed <= 0)
            r->speed = p->ref.u > 0.5 ? p->ref.u : 1.0;
        r->radius = 10;
        x->returning = 1;
        gnc_pilot_event(p, t, "abort", line, "returning to the start: %s", reason);
        gnc_pilot_event(p, t, "replan", r->line,
                        "emergency plan: return to the start %.1f %.1f at depth %.1f m, then "
                        "surface",
                        r->x1, r->y1, r->z);
        begin_leg(p, r, t, "return to the start");
        return;
    }
    gnc_pilot_event(p, t, "abort", line, "surfacing: %s", reason);
    gnc_pilot_event(p, t, "replan", p->m->fx.emergency_line ? p->m->fx.emergency_line : line,
                    "emergency plan: surface here%s",
                    p->m->fx.emergency == GNC_EMERGENCY_RETURN ? " (a return needs the rudder, "
                                                                 "the propeller and the compass)"
                                                               : "");
}
