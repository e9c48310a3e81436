/* SPDX-License-Identifier: MIT
 * auvsim bench sonar: what the forward-looking sonar costs (issue 12:
 * "the step with the sonar's beams at its update rate is measured side by
 * side with the step without them"). One vehicle flying a survey through
 * the fleet step (serial, rk4 at 0.01 s, the pilot at 10 Hz); A: the sonar
 * on at its rate, B: the same mission with `sonar off`; interleaved rounds
 * A B A B, the median of the per-round ratios time(A) / time(B) with its
 * spread; then one scan timed alone. */
#include "bench.h"

#include "dyn.h"
#include "eng.h"
#include "gnc.h"
#include "wld.h"

#include <stdio.h>
#include <string.h>

static double rate_of(const dyn_vehicle *v, const gnc_mission *m, const dyn_env *env_in,
                      long steps, uint64_t *hash, int *disturbed)
{
    static gnc_pilot pilot;
    static dyn_env env;
    env = *env_in;
    env.obstacles = m->fx.obstacle_count ? m->fx.obstacles : NULL;
    env.obstacle_count = m->fx.obstacle_count;
    gnc_error gerr;
    if (gnc_pilot_init(&pilot, m, v, &env, 0.01, 10, -1, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        return 0;
    }
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.dt = 0.01;
    d.env = env;
    d.control = gnc_fleet_control;
    d.control_ctx = &pilot;
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f)
        return 0;
    eng_fleet_states(f)[0] = m->start;
    eng_fleet_commands(f)[0] = m->start_cmd;
    /* Timed in chunks, those during which this thread waited for a CPU
     * left out (bench_time_chunks); *disturbed where most were. */
    const bench_chunked t =
        bench_time_chunks(bench_fleet_steps, f, steps, BENCH_FLEET_CHUNK, BENCH_CHUNK_TOL);
    *disturbed = bench_chunked_disturbed(&t);
    *hash ^= eng_fleet_hash(f) ^ (uint64_t)pilot.fx.sonar.scans;
    eng_fleet_destroy(f);
    return t.per_unit > 0 ? 1 / t.per_unit : 0;
}

/* One mission text with the sonar's line substituted. */
static int mission_with(const char *sonar, const char *body, gnc_mission *m)
{
    char text[2048];
    snprintf(text, sizeof text, "%s\n%s", sonar, body);
    /* the start line first, then the sonar's */
    const char *nl = strchr(body, '\n');
    if (!nl)
        return -1;
    snprintf(text, sizeof text, "%.*s\n%s\n%s", (int)(nl - body), body, sonar, nl + 1);
    gnc_error gerr;
    if (gnc_mission_parse(text, strlen(text), "bench", m, &gerr) != 0) {
        fprintf(stderr, "%s\n", gerr.msg);
        return -1;
    }
    return 0;
}

int bench_sonar(const bench_opts *o)
{
    static dyn_vehicle v;
    dyn_error err;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    FILE *csv = NULL;
    if (o->csv_path) {
        csv = fopen(o->csv_path, "w");
        if (!csv) {
            perror(o->csv_path);
            return 1;
        }
    }
    bench_print_header(o, "auvsim bench sonar: the forward-looking sonar's cost per step");
    static wld_world bay;
    char msg[600];
    const wld_options wo = {.bay_posts = o->quick ? 257 : 0};
    if (wld_open(&bay, "bay", &v, &wo, msg, sizeof msg) != 0) {
        fprintf(stderr, "auvsim bench sonar: bay: %s\n", msg);
        if (csv)
            fclose(csv);
        return 1;
    }
    dyn_env sea;
    dyn_env_world(&sea, &v, 1, 0, NULL, NULL);
    /* The sea with three obstacles ahead and beside the survey's lines;
     * the bay 26 m over its floor at the origin (sand, 86 m), where the
     * lower beams reach the floor. */
    const char *sea_body = "start x=0 y=0 z=30 u=1.5\n"
                           "navigation truth\navoid off\n"
                           "obstacle shape=sphere x=200 y=8 z=30 radius=1.5\n"
                           "obstacle shape=box x=400 y=-20 z=30 length=30 width=8 height=6\n"
                           "obstacle shape=cylinder x=300 y=70 z=30 radius=4 height=30\n"
                           "survey x=0 y=0 length=600 width=300 spacing=60 heading=0 z=30\n";
    const char *bay_body = "start x=0 y=0 z=60 u=1.5\n"
                           "navigation truth\navoid off\n"
                           "survey x=0 y=0 length=600 width=300 spacing=60 heading=0 z=60\n";
    const struct {
        const char *name, *sonar, *body;
        const dyn_env *env;
    } rows[] = {
        {"sea, 3 obstacles", "sonar rate=2", sea_body, &sea},
        {"sea, 3 obstacles", "sonar rate=10", sea_body, &sea},
        {"bay, 26 m over the floor", "sonar rate=2", bay_body, &bay.env},
        {"bay, 26 m over the floor", "sonar rate=10", bay_body, &bay.env},
    };
    const long steps = o->quick ? 3000 : 40000;
    const int rounds = o->quick ? 3 : 9;
    printf("\n## The sonar's cost: one vehicle, serial fleet step, rk4 0.01 s, pilot at 10 Hz, "
           "sonar 15 x 3 beams, 60 x 20 deg, 100 m\n(A: the pilot flying a survey with the "
           "sonar on at the rate shown; B: the same with `sonar off`; %d interleaved rounds "
           "of %ld steps)\n",
           rounds, steps);
    printf("| world | sonar | B steps/s (median) | A steps/s (median) | A/B cost ratio median "
           "| min | max | clean rounds |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
    if (csv)
        fprintf(csv, "world,sonar,b_steps_per_s,a_steps_per_s,ratio_median,ratio_min,ratio_max\n");
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        static gnc_mission ma, mb;
        if (mission_with(rows[r].sonar, rows[r].body, &ma) != 0 ||
            mission_with("sonar off", rows[r].body, &mb) != 0)
            break;
        double ra[16], rb[16], ratio[16];
        unsigned char bad[16];
        uint64_t h = 0;
        for (int k = 0; k < rounds; k++) {
            int da = 0, db = 0;
            ra[k] = rate_of(&v, &ma, rows[r].env, steps, &h, &da);
            rb[k] = rate_of(&v, &mb, rows[r].env, steps, &h, &db);
            ratio[k] = ra[k] > 0 ? rb[k] / ra[k] : 0; /* time A / time B */
            bad[k] = (unsigned char)(da || db);
        }
        const double a = bench_median(ra, rounds), b = bench_median(rb, rounds);
        const bench_ratio x = bench_ratio_of(ratio, bad, rounds);
        printf("| %s | %s | %.0f | %.0f | %.3f | %.3f | %.3f | %d/%d%s |\n", rows[r].name,
               rows[r].sonar, b, a, x.s.median, x.s.min, x.s.max, x.clean, x.rounds,
               x.all_used ? " (loaded)" : "");
        if (csv)
            fprintf(csv, "%s,%s,%.0f,%.0f,%.4f,%.4f,%.4f\n", rows[r].name, rows[r].sonar, b, a,
                    x.s.median, x.s.min, x.s.max);
        char key[96];
        snprintf(key, sizeof key, "sonar/%s/%s", rows[r].name, rows[r].sonar);
        bench_ratio_line(stdout, key, &x);
        if (h == 1)
            printf("(hash %llu)\n", (unsigned long long)h);
        gnc_mission_free(&ma);
        gnc_mission_free(&mb);
    }
    /* One scan alone, on the starting state of each world. */
    for (int w = 0; w < 2; w++) {
        static gnc_mission m;
        if (mission_with("sonar rate=2", w ? bay_body : sea_body, &m) != 0)
            break;
        dyn_env env = w ? bay.env : sea;
        env.obstacles = m.fx.obstacle_count ? m.fx.obstacles : NULL;
        env.obstacle_count = m.fx.obstacle_count;
        gnc_sonar so;
        memset(&so, 0, sizeof so);
        so.cfg = m.fx.sonar;
        gnc_meas meas;
        gnc_sense(&m.start, &env, &meas);
        gnc_nav nav;
        gnc_nav_init(&nav, GNC_NAV_TRUTH, m.start.pos, NULL);
        double per[16];
        const long n = o->quick ? 200 : 2000;
        for (int k = 0; k < rounds; k++) {
            const double t0 = bench_now();
            for (long i = 0; i < n; i++) {
                gnc_sonar_scan(&so, &v, &m.start, &env, &nav, &meas, 1, 0);
                so.scans++;
            }
            per[k] = (bench_now() - t0) / (double)n;
        }
        const double us = bench_median(per, rounds) * 1e6;
        int hits = 0;
        for (int i = 0; i < so.count; i++)
            hits += so.r[i].hit;
        printf("\none scan (%s, %d beams, %d returns): %.2f us, %.3f us a beam; at 2 Hz and dt "
               "0.01 s that is %.3f us a step\n",
               w ? "bay" : "sea with obstacles", so.count, hits, us, us / so.count, us / 50);
        if (csv)
            fprintf(csv, "scan_us_%s,%.4f\n", w ? "bay" : "sea", us);
        gnc_mission_free(&m);
    }
    wld_close(&bay);
    if (csv && fclose(csv) != 0) {
        perror(o->csv_path);
        return 1;
    }
    return 0;
}
