/* SPDX-License-Identifier: MIT
 * libFuzzer harness: mission files (gnc_mission_parse). An error is one
 * line naming the file and its line; a mission that parses has finite,
 * bounded steps, and the pilot prepares it against the built-in vehicle and
 * flies a few updates from its start with finite commands within the
 * vehicle's limits (the guidance and autopilot maths on fuzzed numbers). */
#include "dyn.h"
#include "fuzz_common.h"
#include "gnc.h"

#include <math.h>

static dyn_vehicle vehicle;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    size_t n;
    const char *text = dyn_default_vehicle_text(&n);
    dyn_error err;
    if (dyn_vehicle_parse(text, n, DYN_DEFAULT_VEHICLE_NAME, &vehicle, NULL, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        abort();
    }
    return 0;
}

static void check_step(const gnc_step *s, int lines)
{
    FUZZ_CHECK(s->line >= 1 && s->line <= lines);
    FUZZ_CHECK(s->kind == GNC_STEP_GOTO || s->kind == GNC_STEP_LOITER ||
               s->kind == GNC_STEP_SURFACE);
    const double v[] = {s->x0, s->y0, s->x1, s->y1, s->z, s->alt, s->speed, s->time, s->radius,
                        s->seconds, s->loiter_radius, s->min_altitude, s->max_depth,
                        s->max_time};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        FUZZ_CHECK(isfinite(v[i]));
    FUZZ_CHECK(s->speed > 0 && s->radius > 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gnc_mission m;
    gnc_error err;
    if (gnc_mission_parse((const char *)data, size, "in.mission", &m, &err) != 0) {
        FUZZ_CHECK(strchr(err.msg, '\n') == NULL);
        FUZZ_CHECK(strncmp(err.msg, "in.mission:", 11) == 0);
        for (const char *c = err.msg; *c; c++)
            FUZZ_CHECK((unsigned char)*c >= 0x20 && *c != 0x7f);
        FUZZ_CHECK(m.steps == NULL && m.step_count == 0);
        return 0;
    }
    int lines = 1;
    for (size_t i = 0; i < size; i++)
        lines += data[i] == '\n';
    FUZZ_CHECK(m.step_count > 0 && m.steps);
    FUZZ_CHECK(memchr(m.name, 0, sizeof m.name) != NULL);
    FUZZ_CHECK(isfinite(m.planned_s) && m.planned_s >= 0);
    for (int i = 0; i < 3; i++)
        FUZZ_CHECK(isfinite(m.current[i]) && isfinite(m.start.pos[i]));
    for (int i = 0; i < m.step_count; i++)
        check_step(&m.steps[i], lines);
    /* Prepared and flown for a second of updates in the open sea (no
     * dynamics: the start state held), as `mission run` would begin. */
    static gnc_pilot p;
    dyn_env env;
    memset(&env, 0, sizeof env);
    memcpy(env.current, m.current, sizeof env.current);
    env.surface = 1;
    if (gnc_pilot_init(&p, &m, &vehicle, &env, 0.01, 10, -1, &err) != 0) {
        FUZZ_CHECK(strchr(err.msg, '\n') == NULL);
        gnc_mission_free(&m);
        return 0;
    }
    dyn_command cmd = m.start_cmd;
    for (uint64_t n = 0; n < 100; n++) {
        gnc_pilot_control(&p, n, &m.start, &cmd);
        for (int a = 0; a < DYN_ACT_COUNT; a++)
            FUZZ_CHECK(isfinite(cmd.act[a]) && fabs(cmd.act[a]) <= vehicle.act_max[a] * (1 + 1e-9));
        gnc_event e;
        while (gnc_pilot_next_event(&p, &e))
            FUZZ_CHECK(memchr(e.detail, 0, sizeof e.detail) != NULL);
    }
    gnc_report r;
    gnc_pilot_report(&p, &m.start, &r);
    FUZZ_CHECK(isfinite(r.psi_ref) && isfinite(r.z_ref) && isfinite(r.u_ref) && isfinite(r.xte));
    gnc_mission_free(&m);
    return 0;
}
