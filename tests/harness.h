/* SPDX-License-Identifier: MIT
 * auvsim's test harness: a tiny Box2D-style set of macros.
 * A test is `static int test_name(void)` returning 0 on success; ENSURE
 * prints file:line and the failed expression and returns 1. */
#ifndef AUVSIM_TEST_HARNESS_H
#define AUVSIM_TEST_HARNESS_H

#include <math.h>
#include <stdio.h>

#define ENSURE(cond)                                                                  \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "%s:%d: ENSURE failed: %s\n", __FILE__, __LINE__, #cond); \
            return 1;                                                                 \
        }                                                                             \
    } while (0)

/* |a - b| <= tol, printing both values when it fails. */
#define ENSURE_NEAR(a, b, tol)                                                          \
    do {                                                                                \
        double ensure_a_ = (a), ensure_b_ = (b), ensure_t_ = (tol);                     \
        if (!(fabs(ensure_a_ - ensure_b_) <= ensure_t_)) {                              \
            fprintf(stderr, "%s:%d: ENSURE_NEAR failed: %s = %.17g, %s = %.17g, tol %g\n", \
                    __FILE__, __LINE__, #a, ensure_a_, #b, ensure_b_, ensure_t_);       \
            return 1;                                                                   \
        }                                                                               \
    } while (0)

typedef int test_fn(void);

typedef struct test_case {
    const char *name;
    test_fn *fn;
} test_case;

/* Each module's test source defines one table, ending in {NULL, NULL}. */
extern const test_case test_dynamics_cases[];
extern const test_case test_dynamics_io_cases[]; /* vehicle files and tapes */
extern const test_case test_dynamics_fast_cases[]; /* precomputed, vectorised evaluation */
extern const test_case test_terrain_cases[];
extern const test_case test_mosaic_cases[]; /* tiles:DIR, written with GDAL */
extern const test_case test_paging_cases[]; /* the pager: cells, floor reads, rebase */
extern const test_case test_engine_cases[]; /* threaded: run under TSan in CI */
extern const test_case test_render_cases[]; /* GL: headless EGL on llvmpipe */
extern const test_case test_ui_cases[];     /* GL + synthetic SDL events */
extern const test_case test_ui_pilot_cases[]; /* the window as a user tries it */
extern const test_case test_ui_mission_cases[]; /* pilot --mission (threads) */
extern const test_case test_ui_faults_cases[]; /* faults by tape and key, window collisions */
extern const test_case test_ui_x11_cases[]; /* an X11 window: run under xvfb-run */
extern const test_case test_constraints_cases[]; /* surface, pool, sea floor */
extern const test_case test_gnc_cases[];         /* autopilot, navigator, missions */
extern const test_case test_factors_cases[];     /* obstacles, sonar, faults, replanner */
extern const test_case test_net_cases[];         /* DIS: codec, geodesy, link (threads) */
extern const test_case test_bench_cases[];       /* bench/bench_common.c: ratios, disturbed samples */
extern const test_case test_nav_cases[];         /* sensors, navigation filters, currents */

/* Directory holding the source tree (for vehicles/ and ../shared/data). */
const char *test_source_dir(void);
/* A fresh temporary directory for this test run (removed at exit). */
const char *test_tmp_dir(void);

#endif
