/* SPDX-License-Identifier: MIT
 * One test binary for every module: `auvsim_tests MODULE [FILTER]` runs the
 * tests of MODULE whose name contains FILTER and closes with a summary line
 * "N passed, N failed". ctest runs one entry per module. */
#include "harness.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static char tmp_dir[256];

const char *test_source_dir(void) { return AUVSIM_SOURCE_DIR; }

const char *test_tmp_dir(void)
{
    if (tmp_dir[0] == '\0') {
        snprintf(tmp_dir, sizeof tmp_dir, "/tmp/auvsim-test-XXXXXX");
        if (mkdtemp(tmp_dir) == NULL) {
            perror("mkdtemp");
            exit(2);
        }
    }
    return tmp_dir;
}

static void remove_tmp_dir(void)
{
    if (tmp_dir[0] != '\0') {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp_dir);
        if (system(cmd) != 0)
            fprintf(stderr, "warning: could not remove %s\n", tmp_dir);
    }
}

static const struct {
    const char *module;
    const test_case *cases;
} modules[] = {
    {"dynamics", test_dynamics_cases},
    {"dynamics", test_dynamics_io_cases},
    {"dynamics", test_dynamics_fast_cases},
    {"terrain", test_terrain_cases},
    {"terrain", test_mosaic_cases},
    {"terrain", test_paging_cases},
    {"engine", test_engine_cases},
    {"render", test_render_cases},
    {"ui", test_ui_cases},
    {"ui", test_ui_pilot_cases},
    {"ui_mission", test_ui_mission_cases},
    {"ui_faults", test_ui_faults_cases},
    {"ui_x11", test_ui_x11_cases},
    {"constraints", test_constraints_cases},
    {"gnc", test_gnc_cases},
    {"factors", test_factors_cases},
    {"net", test_net_cases},
    {"nav", test_nav_cases},
    {"bench", test_bench_cases},
};

int main(int argc, char **argv)
{
    const char *module = argc > 1 ? argv[1] : NULL;
    const char *filter = argc > 2 ? argv[2] : NULL;
    int passed = 0, failed = 0, matched_module = 0;
    atexit(remove_tmp_dir);
    for (size_t m = 0; m < sizeof modules / sizeof modules[0]; m++) {
        if (module && strcmp(module, "all") != 0 && strcmp(module, modules[m].module) != 0)
            continue;
        matched_module = 1;
        for (const test_case *t = modules[m].cases; t->name; t++) {
            if (filter && !strstr(t->name, filter))
                continue;
            struct timespec t0, t1;
            clock_gettime(CLOCK_MONOTONIC, &t0);
            int rc = t->fn();
            clock_gettime(CLOCK_MONOTONIC, &t1);
            double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) * 1e-6;
            printf("%-6s %s/%s (%.1f ms)\n", rc == 0 ? "ok" : "FAIL", modules[m].module,
                   t->name, ms);
            fflush(stdout);
            if (rc == 0)
                passed++;
            else
                failed++;
        }
    }
    if (!matched_module) {
        fprintf(stderr, "usage: auvsim_tests [all|dynamics|terrain|engine|constraints] [FILTER]\n");
        return 2;
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 && passed > 0 ? 0 : 1;
}
