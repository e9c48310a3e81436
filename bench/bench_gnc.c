/* SPDX-License-Identifier: MIT
 * auvsim bench gnc: the autopilot's step responses (SMC and PID: rise time,
 * overshoot, settling time, fin activity; deterministic, docs/autonomy.md)
 * and what flying under the autopilot costs: a fleet step with the pilot
 * running inside it (navigator, guidance, autopilot at 10 Hz) against the
 * same step without it, in interleaved rounds A B A B, the median of the
 * per-round ratios with its spread. */
#include "bench.h"

#include "dyn.h"
#include "eng.h"
#include "fio.h"
#include "gnc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void response_table(const dyn_vehicle *v, FILE *csv)
{
    printf("\n## Step responses at 1.5 m/s (open world, rk4 0.01 s, autopilot 10 Hz)\n");
    printf("| law | step | rise 10-90 %% s | overshoot %% | settling (2 %%) s | final error | fin "
           "reversals | fin travel deg | fin max deg | bow reversals |\n");
    printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    if (csv)
        fprintf(csv, "law,step,rise_s,overshoot_pct,settle_s,final_err,fin_reversals,"
                     "fin_travel_deg,fin_max_deg,bow_reversals\n");
    for (int law = 0; law < GNC_LAW_COUNT; law++)
        for (int k = 0; k < 2; k++) {
            gnc_response r;
            gnc_error err;
            const double step = k == 0 ? 90 * DYN_DEG : 10.0;
            if (gnc_step_response(v, (gnc_law)law, (gnc_response_kind)k, 1.5, step, 150, &r,
                                  &err) != 0) {
                printf("| %s | %s | %s |\n", gnc_law_name((gnc_law)law), k ? "depth" : "heading",
                       err.msg);
                continue;
            }
            const char *what = k == 0 ? "heading 90 deg" : "depth 10 m";
            char fin[32];
            if (k == 0)
                snprintf(fin, sizeof fin, "%.2f deg", r.final_err / DYN_DEG);
            else
                snprintf(fin, sizeof fin, "%.3f m", r.final_err);
            printf("| %s | %s | %.1f | %.1f | %.1f | %s | %d | %.1f | %.1f | %d |\n",
                   gnc_law_name((gnc_law)law), what, r.rise_s, r.overshoot, r.settle_s, fin,
                   r.reversals, r.fin_travel / DYN_DEG, r.fin_max / DYN_DEG, r.bow_reversals);
            if (csv)
                fprintf(csv, "%s,%s,%.3f,%.3f,%.3f,%.6g,%d,%.3f,%.3f,%d\n",
                        gnc_law_name((gnc_law)law), k ? "depth_10m" : "heading_90deg", r.rise_s,
                        r.overshoot, r.settle_s, r.final_err, r.reversals,
                        r.fin_travel / DYN_DEG, r.fin_max / DYN_DEG, r.bow_reversals);
        }
}

/* Steps per second of one vehicle stepped by the fleet (serial), with the
 * pilot flying m inside the step or with its commands held. */
static double fleet_rate(const dyn_vehicle *v, const gnc_mission *m, const dyn_env *env,
                         int with_pilot, long steps, uint64_t *hash, int *disturbed)
{
    static gnc_pilot pilot;
    gnc_error gerr;
    if (gnc_pilot_init(&pilot, m, v, env, 0.01, 10, -1, &gerr) != 0)
        return 0;
    eng_fleet_def d = eng_fleet_default_def();
    d.vehicle = v;
    d.mode = ENG_MODE_SERIAL;
    d.workers = 0;
    d.dt = 0.01;
    d.env = *env;
    if (with_pilot) {
        d.control = gnc_fleet_control;
        d.control_ctx = &pilot;
    }
    eng_error err;
    eng_fleet *f = eng_fleet_create(&d, &err);
    if (!f)
        return 0;
    eng_fleet_states(f)[0] = m->start;
    dyn_command c = m->start_cmd;
    c.act[DYN_ACT_RPM] = gnc_trim_rpm(1.5);
    c.act[DYN_ACT_RUDDER] = 2 * DYN_DEG; /* a gentle turn, so that B is not trivial */
    eng_fleet_commands(f)[0] = c;
    /* Timed in chunks, those during which this thread waited for a CPU
     * left out (bench_time_chunks); *disturbed where most were. */
    const bench_chunked t =
        bench_time_chunks(bench_fleet_steps, f, steps, BENCH_FLEET_CHUNK, BENCH_CHUNK_TOL);
    *disturbed = bench_chunked_disturbed(&t);
    *hash ^= eng_fleet_hash(f);
    eng_fleet_destroy(f);
    return t.per_unit > 0 ? 1 / t.per_unit : 0;
}

static void cost_table(const dyn_vehicle *v, int quick, FILE *csv)
{
    const char *text = "start x=0 y=0 z=30 u=1.5\n"
                       "current speed=0.2 toward=90 known=1\n"
                       "survey x=0 y=0 length=600 width=300 spacing=60 heading=0 z=30\n";
    gnc_mission m;
    gnc_error gerr;
    if (gnc_mission_parse(text, strlen(text), "bench", &m, &gerr) != 0) {
        printf("%s\n", gerr.msg);
        return;
    }
    const long steps = quick ? 5000 : 60000;
    const int rounds = quick ? 3 : 9;
    printf("\n## The autopilot's cost: one vehicle, serial fleet step, rk4 0.01 s, pilot at "
           "10 Hz\n(A: the step with the pilot flying a survey inside it; B: the same step, "
           "commands held; %d interleaved rounds of %ld steps)\n",
           rounds, steps);
    printf("| world | B steps/s (median) | A steps/s (median) | A/B cost ratio median | min | "
           "max | clean rounds |\n|---|---:|---:|---:|---:|---:|---:|\n");
    if (csv)
        fprintf(csv, "world,b_steps_per_s,a_steps_per_s,ratio_median,ratio_min,ratio_max\n");
    dyn_env envs[2];
    memset(envs, 0, sizeof envs);
    envs[1].surface = 1;
    envs[1].freeboard = dyn_vehicle_freeboard(v);
    const char *names[2] = {"open", "sea"};
    for (int w = 0; w < 2; w++) {
        double ra[16], rb[16], ratio[16];
        unsigned char bad[16];
        uint64_t h = 0;
        for (int k = 0; k < rounds; k++) {
            int da = 0, db = 0;
            rb[k] = fleet_rate(v, &m, &envs[w], 0, steps, &h, &db);
            ra[k] = fleet_rate(v, &m, &envs[w], 1, steps, &h, &da);
            ratio[k] = ra[k] > 0 ? rb[k] / ra[k] : 0; /* time A / time B */
            bad[k] = (unsigned char)(da || db);
        }
        const double mb = bench_median(rb, rounds), ma = bench_median(ra, rounds);
        const bench_ratio x = bench_ratio_of(ratio, bad, rounds);
        printf("| %s | %.0f | %.0f | %.3f | %.3f | %.3f | %d/%d%s |\n", names[w], mb, ma,
               x.s.median, x.s.min, x.s.max, x.clean, x.rounds, x.all_used ? " (loaded)" : "");
        if (csv)
            fprintf(csv, "%s,%.0f,%.0f,%.4f,%.4f,%.4f\n", names[w], mb, ma, x.s.median, x.s.min,
                    x.s.max);
        char key[64];
        snprintf(key, sizeof key, "gnc/%s", names[w]);
        bench_ratio_line(stdout, key, &x);
        if (h == 1)
            printf("(hash %llu)\n", (unsigned long long)h); /* keep the runs observable */
    }
    /* The pilot's own work, timed alone: every call an update (every = 1),
     * on the state of a vehicle flying the survey, against a dyn_step. */
    static gnc_pilot pilot;
    const dyn_env *env = &envs[0];
    double per_update[16], per_step[16];
    for (int k = 0; k < rounds; k++) {
        if (gnc_pilot_init(&pilot, &m, v, env, 0.1, 10, -1, &gerr) != 0)
            break;
        dyn_state s = m.start;
        dyn_command c = m.start_cmd;
        const long n_upd = steps / 4;
        double t0 = bench_now();
        for (long n = 0; n < n_upd; n++) {
            gnc_pilot_control(&pilot, (uint64_t)n, &s, &c);
            s.pos[0] += 0.15; /* moving along the first survey line */
        }
        per_update[k] = (bench_now() - t0) / (double)n_upd;
        t0 = bench_now();
        for (long n = 0; n < n_upd; n++)
            dyn_step(v, &s, &c, env, 0.01, DYN_RK4, NULL, NULL, NULL, NULL);
        per_step[k] = (bench_now() - t0) / (double)n_upd;
    }
    const double pu = bench_median(per_update, rounds), ps = bench_median(per_step, rounds);
    printf("\nthe pilot alone (open world): %.3f us an update (navigator, guidance, autopilot), "
           "a dyn_step %.3f us: at 10 Hz and dt 0.01 s the pilot adds %.2f %% to a step\n",
           pu * 1e6, ps * 1e6, 100.0 * pu / (10.0 * ps));
    if (csv)
        fprintf(csv, "pilot_update_us,%.4f\ndyn_step_us,%.4f\npilot_share_pct,%.3f\n", pu * 1e6,
                ps * 1e6, 100.0 * pu / (10.0 * ps));
    gnc_mission_free(&m);
}

int bench_gnc(const bench_opts *o)
{
    static dyn_vehicle v;
    dyn_error err;
    if (dyn_vehicle_load_or_default(o->vehicle, &v, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    /* Through a temporary file, renamed into place when complete. */
    fio_file out = {0};
    FILE *csv = NULL;
    if (o->csv_path) {
        if (fio_open(&out, o->csv_path) != 0) {
            fprintf(stderr, "%s: cannot write: %s\n", o->csv_path, strerror(errno));
            return 1;
        }
        csv = out.f;
    }
    bench_print_header(o, "auvsim bench gnc: the autopilot's step responses and its cost");
    response_table(&v, csv);
    cost_table(&v, o->quick, csv);
    if (csv && fio_commit(&out) != 0) {
        fprintf(stderr, "%s: write failed: %s\n", o->csv_path, strerror(errno));
        return 1;
    }
    return 0;
}
