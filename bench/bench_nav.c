/* SPDX-License-Identifier: MIT
 * auvsim bench nav: issue 12's navigation figures (docs/autonomy.md,
 * "Navigation measured"). A 2-hour lawnmower survey over the bay's canyon
 * head, at 30 m altitude, in a current the navigator is not told of (a
 * drift, a tide and a tidal jet along the canyon axis, weaker with depth),
 * with the noisy sensors' default models, flown by dead reckoning, the DVL
 * filter and terrain-aided navigation, from seeded runs: the navigation
 * error against time (median and largest over the seeds), with the filters'
 * stated uncertainty and their normalised estimation error squared. Then
 * what the sensors and the filters cost: the fleet step with the pilot on
 * noisy sensors (and with the tan filter) against the same on exact sensors,
 * interleaved A B A B, the median of the per-round ratios. */
#include "bench.h"

#include "dyn.h"
#include "eng.h"
#include "gnc.h"
#include "wld.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* This thread's CPU time: the serial fleet steps on it, and under load
 * (other jobs on the machine) it counts the work, not the waiting. */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* The water both surveys fly in: the start, the current the navigator is
 * not told of, the sensors and the speed. */
#define SURVEY_START "start x=1000 y=1800 z=30 psi=0 u=1.5\n"
#define SURVEY_WATER \
    "current speed=0.15 toward=60\n" \
    "current_tide speed=0.1 toward=150 period=44712\n" \
    "current_jet x=2500 y=3000 heading=255 width=400 speed=0.2 period=44712 phase=90\n" \
    "current_depth z=0 scale=1\n" \
    "current_depth z=300 scale=0.5\n" \
    "sensors noisy\n" \
    "speed 1.5\n"

static const char SURVEY[] =
    "name bench nav: 2 h survey over the canyon head, current unknown\n"
    SURVEY_START
    SURVEY_WATER
    "survey x=1000 y=1800 length=1800 width=1600 spacing=400 heading=0 altitude=30\n"
    "surface\n";

/* The same survey flown as its legs, surfacing for a minute of GPS fixes
 * after the second and the fourth line (about every 45 min): the DVL
 * filter's error is bounded by the fixes, a sawtooth between them. */
static const char SURVEY_GPS[] =
    "name bench nav: the survey with two GPS fixes\n"
    SURVEY_START
    SURVEY_WATER
    "goto x=2800 y=1800 altitude=30\n"
    "goto x=2800 y=2200 altitude=30\n"
    "goto x=1000 y=2200 altitude=30\n"
    "gps_fix seconds=60\n"
    "goto x=1000 y=2600 altitude=30\n"
    "goto x=2800 y=2600 altitude=30\n"
    "goto x=2800 y=3000 altitude=30\n"
    "goto x=1000 y=3000 altitude=30\n"
    "gps_fix seconds=60\n"
    "goto x=1000 y=3400 altitude=30\n"
    "goto x=2800 y=3400 altitude=30\n"
    "surface\n";

#define NAV_SAMPLES 10 /* every 15 min, 0 .. 135 */
#define NAV_MAX_SEEDS 8
#define NAV_BURSTS 4

typedef struct nav_result {
    double err[NAV_SAMPLES];   /* horizontal navigation error, m */
    double sigma[NAV_SAMPLES]; /* the navigator's 1-sigma (rms of x and y), m */
    double nees_sum;           /* sum of (e' P^-1 e) over the 10 Hz rows, diagonal P */
    long nees_n;
    double t_end, wall, cpu;
    double err_final, sigma_final; /* at the end of the run */
    int gps_fixes;
    long tan_fixes, divergences;
    double distance; /* the distance run over the ground, m */
    /* Each surfacing's GPS fixes (a burst: fixes less than 10 s apart):
     * the time of its first fix, the error and sigma at the row before it
     * and at its last fix. */
    int bursts;
    double burst_t[NAV_BURSTS], before[NAV_BURSTS][2], after[NAV_BURSTS][2];
} nav_result;

/* Fly the survey once; 0, or -1 (message printed). */
static int fly(const dyn_vehicle *v, wld_world *w, gnc_mission *m, gnc_nav_mode mode,
               uint64_t seed, double cap_s, long steps_only, nav_result *out)
{
    static gnc_pilot pilot;
    gnc_error gerr;
    memset(out, 0, sizeof *out);
    m->nav = mode;
    w->env.current_fn = gnc_current_fn;
    w->env.current_ctx = &m->field;
    memcpy(w->env.current, m->current, sizeof m->current);
    if (gnc_pilot_init(&pilot, m, v, &w->env, 0.01, 10, -1, &gerr) != 0 ||
        gnc_pilot_seed(&pilot, seed, 0, &gerr) != 0) {
        printf("%s\n", gerr.msg);
        return -1;
    }
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.dt = 0.01;
    d.env = w->env;
    d.control = gnc_fleet_control;
    d.control_ctx = &pilot;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f) {
        printf("%s\n", err.msg);
        gnc_pilot_free(&pilot);
        return -1;
    }
    dyn_state *s = eng_fleet_states(f);
    s[0] = m->start;
    eng_fleet_commands(f)[0] = m->start_cmd;
    const long nmax = steps_only > 0 ? steps_only : lround(cap_s / 0.01);
    const double t0 = bench_now(), c0 = cpu_now();
    long n = 0;
    int next = 0;
    double last[2] = {0, 0}, prev_err = 0, prev_sigma = 0, t_fix = -1e9;
    long fixes_seen = 0;
    for (; n <= nmax; n++) {
        gnc_report r;
        if (steps_only <= 0 && n % 10 == 0) {
            gnc_pilot_report(&pilot, &s[0], &r);
            const double ex = r.nav[0] - s[0].pos[0], ey = r.nav[1] - s[0].pos[1];
            const double t = (double)n * 0.01;
            if (r.nav_sigma[0] > 0 && r.nav_sigma[1] > 0 && n > 0) {
                out->nees_sum += ex * ex / (r.nav_sigma[0] * r.nav_sigma[0]) +
                                 ey * ey / (r.nav_sigma[1] * r.nav_sigma[1]);
                out->nees_n++;
            }
            const double sg =
                sqrt(0.5 * (r.nav_sigma[0] * r.nav_sigma[0] + r.nav_sigma[1] * r.nav_sigma[1]));
            if (pilot.nav.gps_fixes > fixes_seen) {
                if (t - t_fix > 10 && out->bursts < NAV_BURSTS) {
                    out->burst_t[out->bursts] = t;
                    out->before[out->bursts][0] = prev_err;
                    out->before[out->bursts][1] = prev_sigma;
                    out->bursts++;
                }
                if (out->bursts > 0) { /* the burst's latest fix so far */
                    out->after[out->bursts - 1][0] = hypot(ex, ey);
                    out->after[out->bursts - 1][1] = sg;
                }
                fixes_seen = pilot.nav.gps_fixes;
                t_fix = t;
            }
            prev_err = hypot(ex, ey);
            prev_sigma = sg;
            if (n > 0)
                out->distance += hypot(s[0].pos[0] - last[0], s[0].pos[1] - last[1]);
            last[0] = s[0].pos[0];
            last[1] = s[0].pos[1];
            if (next < NAV_SAMPLES && t >= next * 900.0 - 1e-9) {
                out->err[next] = hypot(ex, ey);
                out->sigma[next] =
                    sqrt(0.5 * (r.nav_sigma[0] * r.nav_sigma[0] + r.nav_sigma[1] * r.nav_sigma[1]));
                next++;
            }
        }
        if (n == nmax || pilot.phase == GNC_PHASE_DONE)
            break;
        if (eng_fleet_step(f)) {
            printf("the run blew up: %s\n", eng_fleet_frozen_reason(f, 0));
            break;
        }
        gnc_event e;
        while (gnc_pilot_next_event(&pilot, &e))
            ;
    }
    out->wall = bench_now() - t0;
    out->cpu = cpu_now() - c0;
    out->t_end = (double)n * 0.01;
    if (steps_only <= 0) { /* the last row: the end of the run */
        gnc_report r;
        gnc_pilot_report(&pilot, &s[0], &r);
        out->err_final = hypot(r.nav[0] - s[0].pos[0], r.nav[1] - s[0].pos[1]);
        out->sigma_final =
            sqrt(0.5 * (r.nav_sigma[0] * r.nav_sigma[0] + r.nav_sigma[1] * r.nav_sigma[1]));
    }
    for (int k = next; k < NAV_SAMPLES; k++)
        out->err[k] = out->sigma[k] = NAN; /* the mission ended before */
    out->gps_fixes = (int)pilot.nav.gps_fixes;
    out->tan_fixes = pilot.nav.tan_fixes;
    out->divergences = pilot.nav.tan_divergences;
    eng_fleet_destroy(f);
    gnc_pilot_free(&pilot);
    return 0;
}

static double median_of(const double *x, int n)
{
    double t[NAV_MAX_SEEDS];
    int k = 0;
    for (int i = 0; i < n; i++)
        if (!isnan(x[i]))
            t[k++] = x[i];
    return k ? bench_median(t, k) : NAN;
}

static double max_of(const double *x, int n)
{
    double m = NAN;
    for (int i = 0; i < n; i++)
        if (!isnan(x[i]) && (isnan(m) || x[i] > m))
            m = x[i];
    return m;
}

/* dvl + gps: the sawtooth's teeth, the error before and after each
 * surfacing's fixes. */
static void burst_table(const nav_result *r, int seeds, FILE *csv)
{
    printf("\n| dvl + gps: surfacing | first fix, min (median) | error before median | max | "
           "sigma before | error after the fixes median | max | sigma after |\n"
           "|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int b = 0; b < NAV_BURSTS; b++) {
        double t[NAV_MAX_SEEDS], eb[NAV_MAX_SEEDS], sb[NAV_MAX_SEEDS], ea[NAV_MAX_SEEDS],
            sa[NAV_MAX_SEEDS];
        int have = 0;
        for (int sd = 0; sd < seeds; sd++) {
            const int ok = b < r[sd].bursts;
            have |= ok;
            t[sd] = ok ? r[sd].burst_t[b] / 60 : NAN;
            eb[sd] = ok ? r[sd].before[b][0] : NAN;
            sb[sd] = ok ? r[sd].before[b][1] : NAN;
            ea[sd] = ok ? r[sd].after[b][0] : NAN;
            sa[sd] = ok ? r[sd].after[b][1] : NAN;
        }
        if (!have)
            break;
        printf("| %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", b + 1,
               median_of(t, seeds), median_of(eb, seeds), max_of(eb, seeds), median_of(sb, seeds),
               median_of(ea, seeds), max_of(ea, seeds), median_of(sa, seeds));
        if (csv)
            fprintf(csv, "gps_burst_%d,%.3f,%.3f,%.3f,%.3f,%.3f\n", b + 1, median_of(t, seeds),
                    median_of(eb, seeds), max_of(eb, seeds), median_of(ea, seeds),
                    max_of(ea, seeds));
    }
}

#define NAV_RUNS 4 /* dead reckoning, dvl, tan on the survey; dvl on the survey with GPS fixes */

static void error_tables(const dyn_vehicle *v, wld_world *w, gnc_mission *m, gnc_mission *mg,
                         int quick, FILE *csv)
{
    const int seeds = quick ? 1 : 5;
    const double cap = quick ? 1800.0 : 9000.0;
    const gnc_nav_mode modes[NAV_RUNS] = {GNC_NAV_DEAD_RECKONING, GNC_NAV_DVL, GNC_NAV_TAN,
                                          GNC_NAV_DVL};
    static const char *const names[NAV_RUNS] = {"dead reckoning", "dvl", "tan", "dvl + gps"};
    static nav_result res[NAV_RUNS][NAV_MAX_SEEDS];
    for (int k = 0; k < NAV_RUNS; k++)
        for (int sd = 0; sd < seeds; sd++)
            if (fly(v, w, k == 3 ? mg : m, modes[k], (uint64_t)(sd + 1), cap, 0, &res[k][sd]) !=
                0)
                return;
    printf("\n## Navigation error against time: the 2-hour bay survey, current unknown\n"
           "(%d seeded runs each, seeds 1..%d; noisy sensors at their default models; median "
           "and largest horizontal error over the seeds, m; sigma: the filter's stated 1-sigma, "
           "median; dvl + gps: the same survey flown as its legs with a minute at the surface "
           "for GPS fixes after the second and the fourth line, the second mission above)\n",
           seeds, seeds);
    printf("| t min | dead reckoning median | max | dvl median | max | dvl sigma | tan median | "
           "max | tan sigma | dvl + gps median | max | sigma |\n"
           "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    if (csv)
        fprintf(csv, "t_min,dr_median,dr_max,dvl_median,dvl_max,dvl_sigma,tan_median,tan_max,"
                     "tan_sigma,dvlgps_median,dvlgps_max,dvlgps_sigma\n");
    for (int j = 0; j < NAV_SAMPLES; j++) {
        double col[NAV_RUNS][3];
        int any = 0;
        for (int k = 0; k < NAV_RUNS; k++) {
            double e[NAV_MAX_SEEDS], sg[NAV_MAX_SEEDS];
            for (int sd = 0; sd < seeds; sd++) {
                e[sd] = res[k][sd].err[j];
                sg[sd] = res[k][sd].sigma[j];
            }
            col[k][0] = median_of(e, seeds);
            col[k][1] = max_of(e, seeds);
            col[k][2] = median_of(sg, seeds);
            any |= !isnan(col[k][0]);
        }
        if (!any)
            continue;
        char cell[NAV_RUNS][3][16];
        for (int k = 0; k < NAV_RUNS; k++)
            for (int q = 0; q < 3; q++) {
                if (isnan(col[k][q])) /* that run had ended: the end row has it */
                    snprintf(cell[k][q], sizeof cell[k][q], "-");
                else
                    snprintf(cell[k][q], sizeof cell[k][q], "%.1f", col[k][q]);
            }
        printf("| %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", j * 15,
               cell[0][0], cell[0][1], cell[1][0], cell[1][1], cell[1][2], cell[2][0], cell[2][1],
               cell[2][2], cell[3][0], cell[3][1], cell[3][2]);
        if (csv)
            fprintf(csv, "%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", j * 15,
                    col[0][0], col[0][1], col[1][0], col[1][1], col[1][2], col[2][0], col[2][1],
                    col[2][2], col[3][0], col[3][1], col[3][2]);
    }
    /* median and largest error, median sigma, minutes, distance km, error / distance */
    double end[NAV_RUNS][6];
    for (int k = 0; k < NAV_RUNS; k++) {
        double e[NAV_MAX_SEEDS], sg[NAV_MAX_SEEDS], te[NAV_MAX_SEEDS], d[NAV_MAX_SEEDS],
            q[NAV_MAX_SEEDS];
        for (int sd = 0; sd < seeds; sd++) {
            e[sd] = res[k][sd].err_final;
            sg[sd] = res[k][sd].sigma_final;
            te[sd] = res[k][sd].t_end;
            d[sd] = res[k][sd].distance;
            q[sd] = d[sd] > 0 ? e[sd] / d[sd] : NAN;
        }
        end[k][0] = median_of(e, seeds);
        end[k][1] = max_of(e, seeds);
        end[k][2] = median_of(sg, seeds);
        end[k][3] = median_of(te, seeds) / 60.0;
        end[k][4] = median_of(d, seeds) / 1000.0;
        end[k][5] = median_of(q, seeds);
    }
    printf("| end (%.0f / %.0f / %.0f / %.0f min) | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | "
           "%.1f | %.1f | %.1f | %.1f | %.1f |\n",
           end[0][3], end[1][3], end[2][3], end[3][3], end[0][0], end[0][1], end[1][0],
           end[1][1], end[1][2], end[2][0], end[2][1], end[2][2], end[3][0], end[3][1],
           end[3][2]);
    if (csv)
        fprintf(csv, "end,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", end[0][0],
                end[0][1], end[1][0], end[1][1], end[1][2], end[2][0], end[2][1], end[2][2],
                end[3][0], end[3][1], end[3][2]);
    printf("\n| navigator | mean NEES (2 dof: 2 is consistent) | runs | mission s (median) | "
           "distance run km (median) | end error / distance (median) | terrain updates "
           "(median) | GPS fixes (median) | tan divergences (all runs) |\n"
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < NAV_RUNS; k++) {
        double nees = 0, te[NAV_MAX_SEEDS], tf[NAV_MAX_SEEDS], gf[NAV_MAX_SEEDS];
        long nn = 0, div = 0;
        for (int sd = 0; sd < seeds; sd++) {
            nees += res[k][sd].nees_sum;
            nn += res[k][sd].nees_n;
            te[sd] = res[k][sd].t_end;
            tf[sd] = (double)res[k][sd].tan_fixes;
            gf[sd] = (double)res[k][sd].gps_fixes;
            div += res[k][sd].divergences;
        }
        char nees_s[16];
        if (k == 0) /* dead reckoning's stated drift model is no filter's covariance */
            snprintf(nees_s, sizeof nees_s, "-");
        else
            snprintf(nees_s, sizeof nees_s, "%.2f", nn ? nees / (double)nn : NAN);
        printf("| %s | %s | %d | %.0f | %.1f | %.3f %% | %.0f | %.0f | %ld |\n", names[k], nees_s,
               seeds, median_of(te, seeds), end[k][4], 100 * end[k][5], median_of(tf, seeds),
               median_of(gf, seeds), div);
        if (csv && k > 0)
            fprintf(csv, "nees_%s,%.4f\n", k == 3 ? "dvl_gps" : gnc_nav_mode_name(modes[k]),
                    nn ? nees / (double)nn : NAN);
        if (csv && k == 2)
            fprintf(csv, "tan_divergences,%ld\n", div);
    }
    burst_table(res[3], seeds, csv);
}

static void cost_table(const dyn_vehicle *v, wld_world *w, gnc_mission *m, int quick, FILE *csv)
{
    const long steps = quick ? 3000 : 30000;
    const int rounds = quick ? 3 : 11;
    /* per round: CPU and wall seconds per step of B, A, C; the ratios */
    double cb[16], ca[16], cc[16], wb[16], wa[16], wc[16], qa[16], qc[16], qaw[16], qcw[16];
    nav_result r;
    for (int k = 0; k < rounds; k++) {
        m->sensors.perfect = 1;
        fly(v, w, m, GNC_NAV_DEAD_RECKONING, 1, 0, steps, &r);
        cb[k] = r.cpu / steps;
        wb[k] = r.wall / steps;
        m->sensors.perfect = 0;
        fly(v, w, m, GNC_NAV_DEAD_RECKONING, 1, 0, steps, &r);
        ca[k] = r.cpu / steps;
        wa[k] = r.wall / steps;
        fly(v, w, m, GNC_NAV_TAN, 1, 0, steps, &r);
        cc[k] = r.cpu / steps;
        wc[k] = r.wall / steps;
        qa[k] = ca[k] / cb[k];
        qc[k] = cc[k] / cb[k];
        qaw[k] = wa[k] / wb[k];
        qcw[k] = wc[k] / wb[k];
    }
    const double mb = bench_median(cb, rounds), ma = bench_median(ca, rounds),
                 mc = bench_median(cc, rounds);
    const double ra = bench_median(qa, rounds), rc = bench_median(qc, rounds);
    const double raw = bench_median(qaw, rounds), rcw = bench_median(qcw, rounds);
    printf("\n## What the sensors and the filters cost: one vehicle in the bay, serial fleet "
           "step, rk4 0.01 s, pilot at 10 Hz\n(B: exact sensors, dead reckoning; A: noisy "
           "sensors, dead reckoning; C: noisy sensors, tan filter (%d particles every %g s); %d "
           "interleaved rounds B A C of %ld steps; this thread's CPU time per step, and the wall "
           "clock's ratio beside it)\n",
           m->navcfg.particles, m->navcfg.tan_interval, rounds, steps);
    printf("| run | CPU us / step (median) | CPU time / B (median) | min | max | wall time / B "
           "(median) |\n|---|---:|---:|---:|---:|---:|\n");
    printf("| B exact sensors | %.3f | 1 | | | 1 |\n", mb * 1e6);
    printf("| A noisy sensors | %.3f | %.3f | %.3f | %.3f | %.3f |\n", ma * 1e6, ra, qa[0],
           qa[rounds - 1], raw);
    printf("| C noisy + tan | %.3f | %.3f | %.3f | %.3f | %.3f |\n", mc * 1e6, rc, qc[0],
           qc[rounds - 1], rcw);
    /* For bench/repeat.sh (the arrays' order no longer matters). */
    const bench_ratio xa = bench_ratio_of(qa, NULL, rounds), xc = bench_ratio_of(qc, NULL, rounds);
    const bench_ratio xaw = bench_ratio_of(qaw, NULL, rounds);
    const bench_ratio xcw = bench_ratio_of(qcw, NULL, rounds);
    bench_ratio_line(stdout, "nav/noisy_over_exact/cpu", &xa);
    bench_ratio_line(stdout, "nav/tan_over_exact/cpu", &xc);
    bench_ratio_line(stdout, "nav/noisy_over_exact/wall", &xaw);
    bench_ratio_line(stdout, "nav/tan_over_exact/wall", &xcw);
    if (csv)
        fprintf(csv, "cost_b_cpu_us,%.4f\ncost_a_ratio_cpu,%.4f\ncost_c_ratio_cpu,%.4f\n"
                     "cost_a_ratio_wall,%.4f\ncost_c_ratio_wall,%.4f\n",
                mb * 1e6, ra, rc, raw, rcw);
}

int bench_nav(const bench_opts *o)
{
    static dyn_vehicle v;
    dyn_error err;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    static wld_world w;
    char msg[600];
    if (wld_open(&w, "bay", &v, NULL, msg, sizeof msg) != 0) {
        fprintf(stderr, "auvsim bench nav: bay: %s\n", msg);
        return 1;
    }
    gnc_mission m;
    gnc_error gerr;
    if (gnc_mission_parse(SURVEY, strlen(SURVEY), "bench-nav", &m, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        wld_close(&w);
        return 1;
    }
    gnc_mission mg;
    if (gnc_mission_parse(SURVEY_GPS, strlen(SURVEY_GPS), "bench-nav-gps", &mg, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        gnc_mission_free(&m);
        wld_close(&w);
        return 1;
    }
    FILE *csv = NULL;
    if (o->csv_path && !(csv = fopen(o->csv_path, "w"))) {
        perror(o->csv_path);
        gnc_mission_free(&mg);
        gnc_mission_free(&m);
        wld_close(&w);
        return 1;
    }
    bench_print_header(o, "auvsim bench nav: navigation error in the bay survey, and the cost "
                          "of the sensors");
    printf("\nthe mission (`auvsim mission run` flies the same with --navigation MODE --seed K):\n"
           "```\n%s```\nand for the dvl + gps column:\n```\n%s```\n",
           SURVEY, SURVEY_GPS);
    error_tables(&v, &w, &m, &mg, o->quick, csv);
    cost_table(&v, &w, &m, o->quick, csv);
    gnc_mission_free(&mg);
    gnc_mission_free(&m);
    wld_close(&w);
    if (csv && fclose(csv) != 0) {
        perror(o->csv_path);
        return 1;
    }
    return 0;
}
