/* SPDX-License-Identifier: MIT
 * Tests of the dynamics module's file formats: vehicle files (every
 * malformed case, its message and line; defaults; byte-exact round trip;
 * edits; failed saves) and tapes (parsing, errors, player timing, writer). */
#include "harness.h"

#include "dyn.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define DEG (DYN_PI / 180.0)

/* Equal strings, printing both when they differ. */
#define ENSURE_STR(a, b)                                                                    \
    do {                                                                                    \
        const char *ensure_sa_ = (a), *ensure_sb_ = (b);                                    \
        if (strcmp(ensure_sa_, ensure_sb_) != 0) {                                          \
            fprintf(stderr, "%s:%d: ENSURE_STR failed:\n  got      '%s'\n  expected '%s'\n", \
                    __FILE__, __LINE__, ensure_sa_, ensure_sb_);                            \
            return 1;                                                                       \
        }                                                                                   \
    } while (0)

/* ------------------------------------------------------------------------
 * Helpers
 * ---------------------------------------------------------------------- */

/* A minimal valid vehicle: every required name, three stations. Line n of
 * this text defines the n-th name below (L on line 1 ... STATION_B on 24). */
static const char *const mini_lines[] = {
    "#define L 5.3",       "#define g 9.81",     "#define W 53400",
    "#define B 53400",     "#define rho 1025",   "#define xG 0",
    "#define yG 0",        "#define zG 0.061",   "#define xB 0",
    "#define yB 0",        "#define zB 0",       "#define Ix 2038",
    "#define Iy 13587",    "#define Iz 13587",   "#define Ixy -13.58",
    "#define Iyz -13.58",  "#define Ixz -13.58", "#define Cdy 0.5",
    "#define Cdz 0.6",     "#define Cd0 0.00385", "#define RPM_MAX 1500",
    "#define STATION_X { -1, 0, 1 }", "#define STATION_H { 0.5, 0.5, 0.5 }",
    "#define STATION_B { 0.5, 0.5, 0.5 }"};
enum { MINI_N = sizeof mini_lines / sizeof mini_lines[0] };

/* The mini text with line `line` (1-based) replaced by `repl` (NULL: removed
 * as an empty line, so that the other line numbers stay) and `extra`
 * appended (may be NULL). */
static char *mini(int line, const char *repl, const char *extra)
{
    size_t cap = 8192 + (repl ? strlen(repl) : 0) + (extra ? strlen(extra) : 0);
    char *s = malloc(cap);
    s[0] = '\0';
    for (int i = 0; i < MINI_N; i++) {
        const char *l = i + 1 == line ? (repl ? repl : "") : mini_lines[i];
        strcat(s, l);
        strcat(s, "\n");
    }
    if (extra)
        strcat(s, extra);
    return s;
}

static dyn_vehicle g_v;
static dyn_error g_err;

/* Parse text as "v.h"; returns the parser's result, message in g_err. */
static int parse_text(const char *text)
{
    g_err.msg[0] = '\0';
    return dyn_vehicle_parse(text, strlen(text), "v.h", &g_v, NULL, &g_err);
}

/* Parse a variant of the mini vehicle and compare the error message. */
static int expect_error(int line, const char *repl, const char *extra, const char *msg)
{
    char *t = mini(line, repl, extra);
    int rc = parse_text(t);
    free(t);
    if (rc != -1) {
        fprintf(stderr, "expected failure '%s', but the parse succeeded\n", msg);
        return 1;
    }
    if (strcmp(g_err.msg, msg) != 0) {
        fprintf(stderr, "  got      '%s'\n  expected '%s'\n", g_err.msg, msg);
        return 1;
    }
    return 0;
}

/* The same with a prefix match, for long messages. */
static int expect_error_prefix(int line, const char *repl, const char *extra, const char *msg)
{
    char *t = mini(line, repl, extra);
    int rc = parse_text(t);
    free(t);
    if (rc != -1 || strncmp(g_err.msg, msg, strlen(msg)) != 0) {
        fprintf(stderr, "  rc %d, got '%s'\n  expected prefix '%s'\n", rc, g_err.msg, msg);
        return 1;
    }
    return 0;
}

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    size_t got = fread(s, 1, (size_t)n, f);
    fclose(f);
    s[got] = '\0';
    if (len)
        *len = got;
    return s;
}

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

static void tmp_path(char *buf, size_t size, const char *name)
{
    snprintf(buf, size, "%s/%s", test_tmp_dir(), name);
}

static void nps_path(char *buf, size_t size)
{
    snprintf(buf, size, "%s/vehicles/nps_auv2.h", test_source_dir());
}

/* ------------------------------------------------------------------------
 * Vehicle files: accepted forms and defaults
 * ---------------------------------------------------------------------- */

static int test_vehicle_mini_loads_with_defaults(void)
{
    char *t = mini(0, NULL, NULL);
    dyn_vehicle_doc *doc = NULL;
    int rc = dyn_vehicle_parse(t, strlen(t), "v.h", &g_v, &doc, &g_err);
    free(t);
    if (rc != 0)
        fprintf(stderr, "%s\n", g_err.msg);
    ENSURE(rc == 0 && doc != NULL);
    ENSURE(g_v.station_count == 3);
    ENSURE(g_v.p[DYN_P_L] == 5.3 && g_v.p[DYN_P_zG] == 0.061 && g_v.p[DYN_P_Ixy] == -13.58);
    /* Absent coefficients are 0, absent options take their defaults. */
    ENSURE(g_v.p[DYN_P_Xpp] == 0 && g_v.p[DYN_P_Nprop] == 0);
    ENSURE(g_v.p[DYN_P_T_FIN] == 0.1 && g_v.p[DYN_P_T_RPM] == 0.1);
    ENSURE(g_v.p[DYN_P_RUDDER_MAX_DEG] == 20 && g_v.p[DYN_P_BOW_MAX_DEG] == 20);
    ENSURE_NEAR(g_v.act_max[DYN_ACT_STERN], 20 * DEG, 1e-15);
    ENSURE(g_v.name[0] == '\0');
    /* Every coefficient and option is reported as defaulted. */
    int expect = 0;
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        expect += dyn_param_kind_of((dyn_param_id)i) != DYN_PK_GEOM;
    char buf[4096];
    int n = dyn_vehicle_doc_defaulted(doc, buf, sizeof buf);
    ENSURE(n == expect);
    ENSURE(strncmp(buf, "RUDDER_MAX_DEG, STERN_MAX_DEG, BOW_MAX_DEG, T_FIN, T_RPM, Xudot, Xpp",
                   strlen("RUDDER_MAX_DEG, STERN_MAX_DEG, BOW_MAX_DEG, T_FIN, T_RPM, Xudot, "
                          "Xpp")) == 0);
    ENSURE(strstr(buf, "Nprop") != NULL && strstr(buf, "L,") == NULL);
    /* A small buffer truncates, the count stays. */
    char small[8];
    ENSURE(dyn_vehicle_doc_defaulted(doc, small, sizeof small) == expect);
    ENSURE(strlen(small) < sizeof small);
    dyn_vehicle_doc_free(doc);
    return 0;
}

/* Comments of both kinds (multi-line too), guards, continued lists, a
 * leading '+', exponents, a string name and CRLF line ends. */
static int test_vehicle_accepts_c_header_forms(void)
{
    const char *text =
        "/* a header\n"
        " * over lines */\n"
        "#ifndef MY_AUV_H\r\n"
        "#define MY_AUV_H\n"
        "// line comment\n"
        "#define VEHICLE_NAME \"My \\\"AUV\\\"\" /* trailing */\n"
        "#define L +5.3e0 // metres\n"
        "#define g 9.81\n#define W 5e4\n#define B 5.0E4\n#define rho 1025.\n"
        "#define xG 0\n#define yG 0\n#define zG .05\n#define xB 0\n#define yB 0\n#define zB 0\n"
        "#define Ix 2038\n#define Iy 13587\n#define Iz 13587\n#define Ixy 0\n#define Iyz 0\n"
        "#define Ixz 0\n#define Cdy 0.5\n#define Cdz 0.6\n#define Cd0 0.00385\n"
        "#define RPM_MAX 1500\n"
        "#define Xpp -2e-3 /* a\n coefficient */\n"
        "#define STATION_X { -2, -1, \\\n"
        "                    0, 1, 2 }\n"
        "#define STATION_H { 0.5, 0.5, 0.5, 0.5, 0.5, }\n"
        "#define   STATION_B   {0.4,0.4,0.4,0.4,0.4}\n"
        "  #  define T_FIN 0.2\n"
        "#endif /* MY_AUV_H */\n";
    int rc = parse_text(text);
    if (rc != 0)
        fprintf(stderr, "%s\n", g_err.msg);
    ENSURE(rc == 0);
    ENSURE_STR(g_v.name, "My \"AUV\"");
    ENSURE(g_v.p[DYN_P_L] == 5.3 && g_v.p[DYN_P_W] == 5e4 && g_v.p[DYN_P_zG] == 0.05);
    ENSURE(g_v.p[DYN_P_Xpp] == -2e-3 && g_v.p[DYN_P_T_FIN] == 0.2);
    ENSURE(g_v.station_count == 5 && g_v.station_x[4] == 2 && g_v.station_b[2] == 0.4);
    return 0;
}

/* vehicles/nps_auv2.h: every number of vehicle-model.md section 2. */
static int test_vehicle_default_file_values(void)
{
    char path[512];
    nps_path(path, sizeof path);
    dyn_vehicle_doc *doc = NULL;
    int rc = dyn_vehicle_load(path, &g_v, &doc, &g_err);
    if (rc != 0)
        fprintf(stderr, "%s\n", g_err.msg);
    ENSURE(rc == 0);
    const double *P = g_v.p;
    ENSURE_STR(g_v.name, "NPS AUV II");
    ENSURE(P[DYN_P_L] == 5.3 && P[DYN_P_g] == 9.81 && P[DYN_P_W] == 53400 &&
           P[DYN_P_B] == 53400 && P[DYN_P_rho] == 1025);
    ENSURE(P[DYN_P_xG] == 0 && P[DYN_P_yG] == 0 && P[DYN_P_zG] == 0.061);
    ENSURE(P[DYN_P_Ix] == 2038 && P[DYN_P_Iy] == 13587 && P[DYN_P_Iz] == 13587);
    ENSURE(P[DYN_P_Ixy] == -13.58 && P[DYN_P_Iyz] == -13.58 && P[DYN_P_Ixz] == -13.58);
    ENSURE(P[DYN_P_Cdy] == 0.5 && P[DYN_P_Cdz] == 0.6 && P[DYN_P_Cd0] == 0.00385);
    ENSURE(P[DYN_P_RPM_MAX] == 1500 && P[DYN_P_T_FIN] == 0.1 && P[DYN_P_T_RPM] == 0.1);
    ENSURE(P[DYN_P_RUDDER_MAX_DEG] == 20 && P[DYN_P_STERN_MAX_DEG] == 20 &&
           P[DYN_P_BOW_MAX_DEG] == 20);
    ENSURE(g_v.station_count == 11);
    for (int k = 0; k < 11; k++) {
        ENSURE_NEAR(g_v.station_x[k], -2.65 + k * 0.53, 1e-12);
        ENSURE(g_v.station_h[k] == 0.53 && g_v.station_b[k] == 0.53);
    }
    /* A sample of each group, and that no coefficient was left out. */
    ENSURE(P[DYN_P_Xudot] == -7.6e-3 && P[DYN_P_Xdsdsn] == -1.6e-3 && P[DYN_P_Xwq] == -2.0e-1);
    ENSURE(P[DYN_P_Yvdot] == -5.5e-2 && P[DYN_P_Ywp] == 2.3e-1 && P[DYN_P_Ydr] == 2.7e-2);
    ENSURE(P[DYN_P_Zwdot] == -2.4e-1 && P[DYN_P_Zdb2] == -1.3e-2 && P[DYN_P_Zdsn] == -1.0e-2);
    ENSURE(P[DYN_P_Kpdot] == -1.0e-3 && P[DYN_P_Kvw] == -1.9e-1 && P[DYN_P_Kpn] == -5.7e-4);
    ENSURE(P[DYN_P_Mqdot] == -1.7e-2 && P[DYN_P_Muw] == 1.0e-1 && P[DYN_P_Mdsn] == -5.2e-3);
    ENSURE(P[DYN_P_Nrdot] == -3.4e-3 && P[DYN_P_Npq] == -2.1e-2 && P[DYN_P_Ndr] == -1.3e-2);
    char buf[256];
    ENSURE(dyn_vehicle_doc_defaulted(doc, buf, sizeof buf) == 0 && buf[0] == '\0');
    ENSURE_NEAR(g_v.mass, 5443.425, 5e-4);
    /* vehicle-model.md's printed mass matrix, to its three decimals. */
    ENSURE_NEAR(g_v.mass_matrix[0][0], 6023.301, 1e-3);
    ENSURE_NEAR(g_v.mass_matrix[1][3], -380.575, 1e-3);
    ENSURE_NEAR(g_v.mass_matrix[2][4], 2749.833, 1e-3);
    ENSURE_NEAR(g_v.mass_matrix[4][4], 50022.282, 1e-3);
    ENSURE_NEAR(g_v.mass_matrix[5][5], 20874.057, 1e-3);
    dyn_vehicle_doc_free(doc);
    return 0;
}

/* The compiled-in default vehicle is the file, byte for byte. */
static int test_vehicle_builtin_default_is_the_file(void)
{
    char path[512];
    nps_path(path, sizeof path);
    size_t flen = 0, blen = 0;
    char *file = read_all(path, &flen);
    const char *builtin = dyn_default_vehicle_text(&blen);
    ENSURE(file && builtin && flen == blen && memcmp(file, builtin, flen) == 0);
    free(file);
    dyn_vehicle a, b;
    ENSURE(dyn_vehicle_load_or_default(NULL, &a, &g_err) == 0);
    ENSURE(dyn_vehicle_load(path, &b, NULL, &g_err) == 0);
    ENSURE(memcmp(a.p, b.p, sizeof a.p) == 0 && strcmp(a.name, b.name) == 0);
    return 0;
}

/* The default vehicle is a C header: every name it defines is usable. This
 * is compiled into the test itself. */
static int test_vehicle_default_file_is_c(void)
{
#include "../vehicles/nps_auv2.h"
    double x[] = STATION_X;
    double h[] = STATION_H;
    ENSURE(sizeof x / sizeof x[0] == 11 && sizeof h / sizeof h[0] == 11);
    ENSURE(x[0] == -2.65 && x[10] == 2.65 && x[5] == 0);
    ENSURE(strcmp(VEHICLE_NAME, "NPS AUV II") == 0);
    ENSURE_NEAR(W / g, 5443.425, 5e-4);
    return 0;
}
/* Undo the header's short macro names for the rest of this file. */
#undef L
#undef g
#undef W
#undef B
#undef rho
#undef xG
#undef yG
#undef zG
#undef xB
#undef yB
#undef zB
#undef Ix
#undef Iy
#undef Iz
#undef Ixy
#undef Iyz
#undef Ixz
#undef Cdy
#undef Cdz
#undef Cd0
#undef Np
#undef Nr
#undef Nv
#undef Kp
#undef Kr
#undef Kv
#undef Mds
#undef Yp
#undef Yr
#undef Yv
#undef Zq
#undef Zw

/* ------------------------------------------------------------------------
 * Vehicle files: every malformed case, with its message and line
 * ---------------------------------------------------------------------- */

static int test_vehicle_error_unknown_name(void)
{
    ENSURE(expect_error(0, NULL, "#define Xpq 1\n",
                        "v.h:25: unknown name 'Xpq' (did you mean 'Xpp'?)") == 0);
    ENSURE(expect_error(0, NULL, "#define STATION_Y { 1, 2 }\n",
                        "v.h:25: unknown name 'STATION_Y' (did you mean 'STATION_X'?)") == 0);
    ENSURE(expect_error(0, NULL, "#define Qwertyuiop 1\n", "v.h:25: unknown name 'Qwertyuiop'") ==
           0);
    /* Names are case-sensitive. */
    ENSURE(expect_error(0, NULL, "#define xpp 1\n",
                        "v.h:25: unknown name 'xpp' (did you mean 'Xpp'?)") == 0);
    return 0;
}

static int test_vehicle_error_duplicate(void)
{
    ENSURE(expect_error(0, NULL, "\n#define Xpp 1\n#define Xpp 2\n",
                        "v.h:27: duplicate definition of 'Xpp' (first defined on line 26)") == 0);
    ENSURE(expect_error(0, NULL, "#define L 5\n",
                        "v.h:25: duplicate definition of 'L' (first defined on line 1)") == 0);
    ENSURE(expect_error(0, NULL, "#define STATION_X { 1, 2, 3 }\n",
                        "v.h:25: duplicate definition of 'STATION_X' (first defined on line "
                        "22)") == 0);
    return 0;
}

static int test_vehicle_error_not_a_number(void)
{
    ENSURE(expect_error(1, "#define L 5.3m", NULL, "v.h:1: L: '5.3m' is not a number") == 0);
    ENSURE(expect_error(1, "#define L (5.3)", NULL, "v.h:1: L: '(5.3)' is not a number") == 0);
    ENSURE(expect_error(1, "#define L five", NULL, "v.h:1: L: 'five' is not a number") == 0);
    ENSURE(expect_error(1, "#define L 5.3 m", NULL,
                        "v.h:1: unexpected text after the value of 'L': 'm'") == 0);
    ENSURE(expect_error(1, "#define L 010", NULL,
                        "v.h:1: L: '010' is an octal number in C; write it without the leading "
                        "0") == 0);
    ENSURE(expect_error(22, "#define STATION_X { -1, zero, 1 }", NULL,
                        "v.h:22: STATION_X element 2: 'zero' is not a number") == 0);
    ENSURE(expect_error(22, "#define STATION_X { -1 0 1 }", NULL,
                        "v.h:22: STATION_X: expected ',' or '}' in the list, found '0'") == 0);
    ENSURE(expect_error(0, NULL, "#define Xpp\n", "v.h:25: 'Xpp' has no value") == 0);
    return 0;
}

static int test_vehicle_error_nan_inf(void)
{
    ENSURE(expect_error(1, "#define L NAN", NULL,
                        "v.h:1: L: 'NAN' is not a finite number (NaN or inf)") == 0);
    ENSURE(expect_error(1, "#define L -inf", NULL,
                        "v.h:1: L: '-inf' is not a finite number (NaN or inf)") == 0);
    ENSURE(expect_error(1, "#define L 1e999", NULL,
                        "v.h:1: L: '1e999' is not a finite number (NaN or inf)") == 0);
    ENSURE(expect_error(23, "#define STATION_H { 0.5, nan, 0.5 }", NULL,
                        "v.h:23: STATION_H element 2: 'nan' is not a finite number (NaN or "
                        "inf)") == 0);
    return 0;
}

static int test_vehicle_error_missing_names(void)
{
    char *t = mini(1, NULL, NULL);
    /* Remove rho (line 5) and STATION_B (line 24) too. */
    char *p = strstr(t, "#define rho 1025\n");
    memset(p, ' ', strlen("#define rho 1025"));
    p = strstr(t, "#define STATION_B");
    *p = '\0';
    int rc = parse_text(t);
    free(t);
    ENSURE(rc == -1);
    ENSURE_STR(g_err.msg, "v.h: missing required names: L, rho, STATION_B");
    ENSURE(parse_text("") == -1);
    ENSURE(strncmp(g_err.msg, "v.h: missing required names: L, g, W, B, rho, xG", 48) == 0);
    ENSURE(strstr(g_err.msg, "RPM_MAX, STATION_X, STATION_H, STATION_B") != NULL);
    return 0;
}

static int test_vehicle_error_list_vs_number(void)
{
    ENSURE(expect_error(1, "#define L { 1, 2 }", NULL,
                        "v.h:1: 'L' needs a number, not a list") == 0);
    ENSURE(expect_error(1, "#define L \"5.3\"", NULL,
                        "v.h:1: 'L' needs a number, not a string") == 0);
    ENSURE(expect_error(22, "#define STATION_X 5", NULL,
                        "v.h:22: 'STATION_X' needs a list { a, b, ... }, not a number") == 0);
    ENSURE(expect_error(0, NULL, "#define VEHICLE_NAME 5\n",
                        "v.h:25: 'VEHICLE_NAME' needs a string, not a number") == 0);
    return 0;
}

static int test_vehicle_error_stations(void)
{
    ENSURE(expect_error(23, "#define STATION_H { 0.5, 0.5 }", NULL,
                        "v.h:23: STATION_H has 2 values but STATION_X has 3 (the station lists "
                        "must have equal lengths)") == 0);
    ENSURE(expect_error(22, "#define STATION_X { -1, 1, 0 }", NULL,
                        "v.h:22: STATION_X must increase strictly: value 3 (0) is not greater "
                        "than value 2 (1)") == 0);
    ENSURE(expect_error(22, "#define STATION_X { -1, 0, 0 }", NULL,
                        "v.h:22: STATION_X must increase strictly: value 3 (0) is not greater "
                        "than value 2 (0)") == 0);
    char *t = mini(22, "#define STATION_X { 0 }", NULL);
    char *p = strstr(t, "{ 0.5, 0.5, 0.5 }");
    memcpy(p, "{ 0.5           }", 17);
    p = strstr(t, "{ 0.5, 0.5, 0.5 }");
    memcpy(p, "{ 0.5           }", 17);
    int rc = parse_text(t);
    free(t);
    ENSURE(rc == -1);
    ENSURE_STR(g_err.msg, "v.h:22: STATION_X needs at least 2 stations (has 1)");
    ENSURE(expect_error(24, "#define STATION_B { 0.5, -0.5, 0.5 }", NULL,
                        "v.h:24: STATION_B value 2 is negative") == 0);
    /* More than DYN_MAX_STATIONS values is an error, not a truncation. */
    char big[8192] = "#define STATION_X { 0";
    for (int k = 1; k <= DYN_MAX_STATIONS; k++)
        snprintf(big + strlen(big), sizeof big - strlen(big), ", %d", k);
    strcat(big, " }");
    char expect[200];
    snprintf(expect, sizeof expect,
             "v.h:22: STATION_X has more than %d values (the most stations auvsim supports)",
             DYN_MAX_STATIONS);
    ENSURE(expect_error(22, big, NULL, expect) == 0);
    return 0;
}

static int test_vehicle_error_physical(void)
{
    ENSURE(expect_error(3, "#define W -5", NULL,
                        "v.h:3: W (weight) must be positive: mass W/g would be negative (got "
                        "-5)") == 0);
    ENSURE(expect_error(3, "#define W 0", NULL,
                        "v.h:3: W (weight) must be positive: mass W/g would be zero (got 0)") ==
           0);
    ENSURE(expect_error(1, "#define L 0", NULL, "v.h:1: L (hull length) must be positive (got "
                                                "0)") == 0);
    ENSURE(expect_error(1, "#define L -5.3", NULL,
                        "v.h:1: L (hull length) must be positive (got -5.3)") == 0);
    /* Not positive definite: reported on the Ix line (12). */
    ENSURE(expect_error_prefix(12, "#define Ix -1", NULL, "v.h:12: the inertia matrix") == 0);
    ENSURE(strstr(g_err.msg, "not positive definite") != NULL);
    ENSURE(expect_error_prefix(15, "#define Ixy 6000", NULL, "v.h:12: the inertia matrix") == 0);
    /* dyn_vehicle_derive's other checks get their name's line. */
    ENSURE(expect_error(21, "#define RPM_MAX 0", NULL,
                        "v.h:21: RPM_MAX must be positive (got 0)") == 0);
    ENSURE(expect_error(0, NULL, "#define T_FIN -1\n", "v.h:25: T_FIN must be positive (got -1)") ==
           0);
    return 0;
}

static int test_vehicle_error_unterminated(void)
{
    ENSURE(expect_error(0, NULL, "/* no end\n\n",
                        "v.h:25: unterminated comment (/* without */)") == 0);
    ENSURE(expect_error(0, NULL, "#define Xpp 1 /* no end\n",
                        "v.h:25: unterminated comment (/* without */)") == 0);
    ENSURE(expect_error(22, "#define STATION_X { -1, 0, 1", NULL,
                        "v.h:22: STATION_X: unterminated list (no '}'; a list continues onto the "
                        "next line only after a trailing backslash)") == 0);
    /* A list over lines without the backslash is unterminated on its line. */
    ENSURE(expect_error_prefix(22, "#define STATION_X { -1, 0,\n 1 }", NULL,
                               "v.h:22: STATION_X: unterminated list") == 0);
    ENSURE(expect_error(0, NULL, "#define VEHICLE_NAME \"abc\n",
                        "v.h:25: VEHICLE_NAME: unterminated string (no closing '\"' on the "
                        "line)") == 0);
    return 0;
}

static int test_vehicle_error_not_a_define(void)
{
    ENSURE(expect_error(0, NULL, "double x = 1;\n",
                        "v.h:25: expected a '#define NAME VALUE' line, found 'double x = 1;'") ==
           0);
    ENSURE(expect_error(0, NULL, "\n\nL = 5\n",
                        "v.h:27: expected a '#define NAME VALUE' line, found 'L = 5'") == 0);
    ENSURE(expect_error_prefix(0, NULL, "#include <stdio.h>\n",
                               "v.h:25: unsupported preprocessor line '#include'") == 0);
    ENSURE(expect_error(0, NULL, "#define VEHICLE_NAME \"0123456789012345678901234567890123456789"
                                 "012345678901234567890123\"\n",
                        "v.h:25: VEHICLE_NAME is longer than 63 characters") == 0);
    ENSURE(parse_text("#ifndef A // not /* a comment\n#endif // x /* y\n") == -1);
    ENSURE(strncmp(g_err.msg, "v.h: missing required names: L,", 31) == 0);
    ENSURE(expect_error(0, NULL, "#define SQ(x) ((x)*(x))\n",
                        "v.h:25: 'SQ' is a function-like macro, not a vehicle value") == 0);
    /* A line continued by a backslash counts its lines for later messages. */
    ENSURE(expect_error(0, NULL, "#define STATION_Q \\\n 5\n#define Xqp 1\n",
                        "v.h:25: unknown name 'STATION_Q' (did you mean 'STATION_X'?)") == 0);
    ENSURE(expect_error(0, NULL, "/* two\nlines */ #define Xpq 1\n",
                        "v.h:26: unknown name 'Xpq' (did you mean 'Xpp'?)") == 0);
    return 0;
}

static int test_vehicle_load_missing_file(void)
{
    char path[512];
    tmp_path(path, sizeof path, "does-not-exist.h");
    ENSURE(dyn_vehicle_load(path, &g_v, NULL, &g_err) == -1);
    ENSURE(strncmp(g_err.msg, path, strlen(path)) == 0);
    ENSURE(strstr(g_err.msg, ": cannot open: ") != NULL);
    return 0;
}

/* ------------------------------------------------------------------------
 * Vehicle files: saving
 * ---------------------------------------------------------------------- */

static int test_vehicle_round_trip_byte_for_byte(void)
{
    char src[512], dst[512];
    nps_path(src, sizeof src);
    tmp_path(dst, sizeof dst, "rt.h");
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_load(src, &g_v, &doc, &g_err) == 0);
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    size_t la = 0, lb = 0;
    char *a = read_all(src, &la), *b = read_all(dst, &lb);
    ENSURE(a && b && la == lb && memcmp(a, b, la) == 0);
    free(a);
    free(b);
    dyn_vehicle_doc_free(doc);
    /* The same for a file with defaulted names, odd spacing and a guard. */
    const char *odd = "#ifndef X_H\n#define X_H\n";
    char *t = mini(0, NULL, "#define Xpp   +7.0e-3   // c\n#define STATION_Q_OK\n#endif\n");
    size_t n = strlen(odd) + strlen(t) + 1;
    char *text = malloc(n);
    snprintf(text, n, "%s%s", odd, t);
    free(t);
    ENSURE(dyn_vehicle_parse(text, strlen(text), "x.h", &g_v, &doc, &g_err) == 0);
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    b = read_all(dst, &lb);
    ENSURE(b && strcmp(b, text) == 0);
    free(b);
    free(text);
    dyn_vehicle_doc_free(doc);
    return 0;
}

static int test_vehicle_edit_saved_in_place(void)
{
    char src[512], dst[512];
    nps_path(src, sizeof src);
    tmp_path(dst, sizeof dst, "edit.h");
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_load(src, &g_v, &doc, &g_err) == 0);
    ENSURE(dyn_vehicle_set(&g_v, "Xpp", 0.0123, &g_err) == 0);
    ENSURE(dyn_vehicle_set(&g_v, "Ix", 2100.5, &g_err) == 0);
    g_v.station_b[2] = 0.1 + 0.2; /* needs 17 digits */
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    char *saved = read_all(dst, NULL);
    ENSURE(saved != NULL);
    /* Only the value text changed; the rest of each line is kept. */
    ENSURE(strstr(saved, "\n#define Xpp 0.0123       /* angular-angular */\n") != NULL);
    ENSURE(strstr(saved, "\n#define Ix 2100.5          /* moments of inertia") != NULL);
    ENSURE(strstr(saved, "#define STATION_B { 0.53, 0.53, 0.30000000000000004, 0.53,") != NULL);
    char *orig = read_all(src, NULL);
    ENSURE(strlen(saved) == strlen(orig) + strlen("0.0123") - strlen("7.0e-3") +
                                strlen("2100.5") - strlen("2038") +
                                strlen("0.30000000000000004") - strlen("0.53"));
    free(orig);
    free(saved);
    dyn_vehicle_doc_free(doc);
    /* Re-loaded, the edits are there and nothing else moved. */
    dyn_vehicle w;
    ENSURE(dyn_vehicle_load(dst, &w, NULL, &g_err) == 0);
    ENSURE(w.p[DYN_P_Xpp] == 0.0123 && w.p[DYN_P_Ix] == 2100.5);
    ENSURE(w.station_b[2] == 0.1 + 0.2);
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        ENSURE(w.p[i] == g_v.p[i]);
    return 0;
}

static int test_vehicle_absent_names_appended(void)
{
    char dst[512];
    tmp_path(dst, sizeof dst, "append.h");
    char *t = mini(0, NULL, "#endif\n");
    /* Wrap in a guard so the block must go before the #endif. */
    size_t n = strlen(t) + 64;
    char *text = malloc(n);
    snprintf(text, n, "#ifndef A_H\n#define A_H\n%s", t);
    free(t);
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_parse(text, strlen(text), dst, &g_v, &doc, &g_err) == 0);
    ENSURE(dyn_vehicle_set(&g_v, "T_FIN", 0.25, &g_err) == 0);
    ENSURE(dyn_vehicle_set(&g_v, "Nvw", -2.7e-2, &g_err) == 0);
    snprintf(g_v.name, sizeof g_v.name, "Test \"boat\"");
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    char *saved = read_all(dst, NULL);
    ENSURE(saved != NULL);
    /* The original text is kept up to the #endif, then the block. */
    size_t keep = strlen(text) - strlen("#endif\n");
    ENSURE(strncmp(saved, text, keep) == 0);
    const char *block = saved + keep;
    ENSURE(strncmp(block, "\n/* Added by auvsim ", 20) == 0);
    ENSURE(strstr(block, "\n#define VEHICLE_NAME \"Test \\\"boat\\\"\"\n") != NULL);
    ENSURE(strstr(block, "\n#define T_FIN 0.25\n") != NULL);
    ENSURE(strstr(block, "\n#define Nvw -0.027\n") != NULL);
    ENSURE(strstr(block, "Xpp") == NULL); /* unchanged defaults stay out */
    size_t sl = strlen(saved);
    ENSURE(sl > 9 && strcmp(saved + sl - 9, "\n\n#endif\n") == 0);
    free(saved);
    dyn_vehicle_doc_free(doc);
    dyn_vehicle w;
    ENSURE(dyn_vehicle_load(dst, &w, &doc, &g_err) == 0);
    ENSURE(w.p[DYN_P_T_FIN] == 0.25 && w.p[DYN_P_Nvw] == -2.7e-2);
    ENSURE_STR(w.name, "Test \"boat\"");
    /* Saving that again changes nothing. */
    char *before = read_all(dst, NULL);
    ENSURE(dyn_vehicle_save(doc, &w, dst, &g_err) == 0);
    char *after = read_all(dst, NULL);
    ENSURE(before && after && strcmp(before, after) == 0);
    free(before);
    free(after);
    dyn_vehicle_doc_free(doc);
    free(text);
    return 0;
}

/* A changed station count rewrites the whole list; a file without a
 * document is written from scratch; both read back equal. */
static int test_vehicle_save_new_lists_and_no_doc(void)
{
    char src[512], dst[512];
    nps_path(src, sizeof src);
    tmp_path(dst, sizeof dst, "stations.h");
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_load(src, &g_v, &doc, &g_err) == 0);
    g_v.station_count = 21;
    for (int k = 0; k < 21; k++) {
        g_v.station_x[k] = -2.65 + k * 0.265;
        g_v.station_h[k] = g_v.station_b[k] = 0.5;
    }
    ENSURE(dyn_vehicle_derive(&g_v, &g_err) == 0);
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    dyn_vehicle_doc_free(doc);
    dyn_vehicle w;
    ENSURE(dyn_vehicle_load(dst, &w, NULL, &g_err) == 0);
    ENSURE(w.station_count == 21);
    for (int k = 0; k < 21; k++)
        ENSURE(w.station_x[k] == g_v.station_x[k] && w.station_h[k] == 0.5);
    tmp_path(dst, sizeof dst, "nodoc.h");
    ENSURE(dyn_vehicle_save(NULL, &g_v, dst, &g_err) == 0);
    ENSURE(dyn_vehicle_load(dst, &w, &doc, &g_err) == 0);
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        ENSURE(w.p[i] == g_v.p[i]);
    ENSURE_STR(w.name, "NPS AUV II");
    char buf[64];
    ENSURE(dyn_vehicle_doc_defaulted(doc, buf, sizeof buf) == 0);
    dyn_vehicle_doc_free(doc);
    return 0;
}

/* Values are written in the shortest decimal that reads back exactly. */
static int test_vehicle_save_shortest_numbers(void)
{
    char dst[512];
    tmp_path(dst, sizeof dst, "short.h");
    char *t = mini(0, NULL, NULL);
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_parse(t, strlen(t), dst, &g_v, &doc, &g_err) == 0);
    free(t);
    static const struct {
        double v;
        const char *text;
    } cases[] = {{0.1, "0.1"},           {1.0 / 3, "0.3333333333333333"},
                 {-2e-3, "-0.002"},      {5443.4, "5443.4"},
                 {1e-20, "1e-20"},       {123456789012.0, "123456789012"},
                 {-7.6e-3, "-0.0076"}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        g_v.p[DYN_P_Xpp] = cases[i].v;
        ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
        char *s = read_all(dst, NULL);
        char want[80];
        snprintf(want, sizeof want, "\n#define Xpp %s\n", cases[i].text);
        if (!s || !strstr(s, want)) {
            fprintf(stderr, "expected '%s' in:\n%s\n", want, s ? s : "(null)");
            free(s);
            return 1;
        }
        free(s);
    }
    dyn_vehicle_doc_free(doc);
    return 0;
}

static int count_entries(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

/* A failed save leaves the old file (or whatever is there) intact and no
 * temporary file behind; the message names the path. */
static int test_vehicle_save_failure_leaves_old_file(void)
{
    char src[512], dst[600], dir[512];
    nps_path(src, sizeof src);
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_load(src, &g_v, &doc, &g_err) == 0);
    /* A directory that does not exist. */
    tmp_path(dst, sizeof dst, "no/such/dir/v.h");
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == -1);
    ENSURE(strncmp(g_err.msg, dst, strlen(dst)) == 0 && strstr(g_err.msg, "cannot save"));
    /* The rename fails (the target is a directory): it stays, and so does
     * what is in it, and the temporary file is removed. */
    tmp_path(dir, sizeof dir, "savefail");
    ENSURE(mkdir(dir, 0755) == 0);
    snprintf(dst, sizeof dst, "%s/target.h", dir);
    ENSURE(mkdir(dst, 0755) == 0);
    char inner[700];
    snprintf(inner, sizeof inner, "%s/keep.txt", dst);
    ENSURE(write_text(inner, "old\n") == 0);
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == -1);
    ENSURE(strncmp(g_err.msg, dst, strlen(dst)) == 0);
    char *old = read_all(inner, NULL);
    ENSURE(old && strcmp(old, "old\n") == 0);
    free(old);
    ENSURE(count_entries(dir, ".target.h.") == 0);
    ENSURE(count_entries(dir, "target.h") == 1);
    /* A read-only directory (only meaningful when not root). */
    if (geteuid() != 0) {
        char ro[400];
        tmp_path(ro, sizeof ro, "readonly");
        ENSURE(mkdir(ro, 0755) == 0);
        snprintf(dst, sizeof dst, "%s/v.h", ro);
        ENSURE(write_text(dst, "old file\n") == 0);
        ENSURE(chmod(ro, 0555) == 0);
        int rc = dyn_vehicle_save(doc, &g_v, dst, &g_err);
        chmod(ro, 0755);
        ENSURE(rc == -1);
        old = read_all(dst, NULL);
        ENSURE(old && strcmp(old, "old file\n") == 0);
        free(old);
    }
    dyn_vehicle_doc_free(doc);
    return 0;
}

/* A successful save keeps the old file's permissions. */
static int test_vehicle_save_keeps_mode(void)
{
    char dst[512];
    tmp_path(dst, sizeof dst, "mode.h");
    char *t = mini(0, NULL, NULL);
    ENSURE(write_text(dst, t) == 0);
    free(t);
    ENSURE(chmod(dst, 0640) == 0);
    dyn_vehicle_doc *doc = NULL;
    ENSURE(dyn_vehicle_load(dst, &g_v, &doc, &g_err) == 0);
    g_v.p[DYN_P_Xpp] = 1;
    ENSURE(dyn_vehicle_save(doc, &g_v, dst, &g_err) == 0);
    struct stat st;
    ENSURE(stat(dst, &st) == 0 && (st.st_mode & 0777) == 0640);
    dyn_vehicle_doc_free(doc);
    return 0;
}

/* ------------------------------------------------------------------------
 * Tapes
 * ---------------------------------------------------------------------- */

static dyn_tape g_tape;

static int tape_text(const char *text)
{
    g_err.msg[0] = '\0';
    return dyn_tape_parse(text, strlen(text), "t.tape", &g_tape, &g_err);
}

static int expect_tape_error(const char *text, const char *msg)
{
    int rc = tape_text(text);
    dyn_tape_free(&g_tape);
    if (rc != -1 || strcmp(g_err.msg, msg) != 0) {
        fprintf(stderr, "  rc %d\n  got      '%s'\n  expected '%s'\n", rc, g_err.msg, msg);
        return 1;
    }
    return 0;
}

static int test_tape_interfaces_example(void)
{
    const char *text = "# auvsim tape 1\n"
                       "init u=2.5 z=10 rpm=1989.4368\n"
                       "5.0 rudder=15\n"
                       "5.0 stern=10 bow_port=-2 bow_stbd=-2\n"
                       "15.0 stern=0\n"
                       "end 60.0\n";
    ENSURE(tape_text(text) == 0);
    const dyn_tape *t = &g_tape;
    ENSURE(t->init.nu[0] == 2.5 && t->init.pos[2] == 10 && t->init.act[DYN_ACT_RPM] == 1989.4368);
    ENSURE(t->init.pos[0] == 0 && t->init.nu[1] == 0 && t->init.act[DYN_ACT_RUDDER] == 0);
    ENSURE(t->init_cmd.act[DYN_ACT_RPM] == 1989.4368 && t->init_cmd.act[DYN_ACT_STERN] == 0);
    ENSURE(t->init.quat[0] == 1 && t->init.quat[1] == 0 && t->init.quat[3] == 0);
    ENSURE(t->event_count == 5);
    ENSURE(t->events[0].t == 5.0 && t->events[0].key == DYN_ACT_RUDDER);
    ENSURE_NEAR(t->events[0].value, 15 * DEG, 1e-15);
    ENSURE(t->events[0].line == 3);
    ENSURE(t->events[1].key == DYN_ACT_STERN && t->events[1].line == 4);
    ENSURE_NEAR(t->events[1].value, 10 * DEG, 1e-15);
    ENSURE(t->events[2].key == DYN_ACT_BOW_PORT && t->events[3].key == DYN_ACT_BOW_STBD);
    ENSURE_NEAR(t->events[3].value, -2 * DEG, 1e-15);
    ENSURE(t->events[4].t == 15.0 && t->events[4].key == DYN_ACT_STERN &&
           t->events[4].value == 0);
    ENSURE(t->has_end && t->end == 60.0 && dyn_tape_duration(t) == 60.0);
    dyn_tape_free(&g_tape);
    return 0;
}

static int test_tape_init_keys_and_comments(void)
{
    const char *text = "  # leading comment, blank lines follow\n\n"
                       "init x=1 y=-2 z=3 phi=10 theta=-20 psi=30 u=1.5 v=0.1 w=-0.2 p=1 q=2 "
                       "r=-3 rudder=5 stern=-4 bow=3 rpm=+800  # trailing\n"
                       "1e1 bow=-1 # both bow planes\r\n"
                       "  \t \n";
    ENSURE(tape_text(text) == 0);
    const dyn_state *s = &g_tape.init;
    ENSURE(s->pos[0] == 1 && s->pos[1] == -2 && s->pos[2] == 3);
    ENSURE(s->nu[0] == 1.5 && s->nu[1] == 0.1 && s->nu[2] == -0.2);
    ENSURE_NEAR(s->nu[3], 1 * DEG, 1e-15);
    ENSURE_NEAR(s->nu[5], -3 * DEG, 1e-15);
    double phi, theta, psi;
    dyn_state_euler(s, &phi, &theta, &psi);
    ENSURE_NEAR(phi, 10 * DEG, 1e-12);
    ENSURE_NEAR(theta, -20 * DEG, 1e-12);
    ENSURE_NEAR(psi, 30 * DEG, 1e-12);
    ENSURE_NEAR(s->act[DYN_ACT_RUDDER], 5 * DEG, 1e-15);
    ENSURE_NEAR(s->act[DYN_ACT_STERN], -4 * DEG, 1e-15);
    ENSURE(s->act[DYN_ACT_BOW_PORT] == 3 * DEG && s->act[DYN_ACT_BOW_STBD] == 3 * DEG);
    ENSURE(s->act[DYN_ACT_RPM] == 800);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        ENSURE(g_tape.init_cmd.act[a] == s->act[a]);
    ENSURE(g_tape.event_count == 2 && g_tape.events[0].t == 10);
    ENSURE(g_tape.events[0].key == DYN_ACT_BOW_PORT && g_tape.events[1].key == DYN_ACT_BOW_STBD);
    ENSURE(g_tape.events[1].value == -1 * DEG && g_tape.events[1].line == 4);
    /* No end line: the last event plus 10 s. */
    ENSURE(!g_tape.has_end && dyn_tape_duration(&g_tape) == 20.0);
    dyn_tape_free(&g_tape);
    /* A bare init is a state at rest. */
    ENSURE(tape_text("init\n") == 0);
    ENSURE(g_tape.event_count == 0 && dyn_tape_duration(&g_tape) == 10.0);
    ENSURE(g_tape.init.quat[0] == 1 && g_tape.init.nu[0] == 0);
    dyn_tape_free(&g_tape);
    return 0;
}

static int test_tape_errors(void)
{
    ENSURE(expect_tape_error("init u=2\n5 ruder=3\n",
                             "t.tape:2: unknown key 'ruder' (did you mean 'rudder'?)") == 0);
    ENSURE(expect_tape_error("init speed=2\n", "t.tape:1: unknown key 'speed' (keys: x y z phi "
                                               "theta psi qw qx qy qz u v w p q r rudder stern "
                                               "bow_port bow_stbd bow rpm)") == 0);
    /* The attitude's quaternion (a tape recorded mid-flight): all four, a
     * unit one, the same attitude as phi theta psi when both are given. */
    ENSURE(expect_tape_error("init u=2 qw=1\n",
                             "t.tape:1: init: qw qx qy qz come together (the attitude's "
                             "quaternion)") == 0);
    ENSURE(expect_tape_error("init qw=1 qx=0.1 qy=0 qz=0\n",
                             "t.tape:1: init: qw qx qy qz is not a unit quaternion (its norm is "
                             "1.00498756)") == 0);
    ENSURE(expect_tape_error("init psi=90 qw=1 qx=0 qy=0 qz=0\n",
                             "t.tape:1: init: phi theta psi and qw qx qy qz are not the same "
                             "attitude") == 0);
    ENSURE(tape_text("init psi=180 qw=0 qx=0 qy=0 qz=-1\n") == 0); /* -q is q's attitude */
    ENSURE(g_tape.init.quat[0] == 0 && g_tape.init.quat[3] == -1);
    dyn_tape_free(&g_tape);
    ENSURE(expect_tape_error("init u=2 tetha=4\n",
                             "t.tape:1: unknown key 'tetha' (did you mean 'theta'?)") == 0);
    ENSURE(expect_tape_error("init u=fast\n", "t.tape:1: u: 'fast' is not a number") == 0);
    ENSURE(expect_tape_error("init u=2.5.1\n", "t.tape:1: u: '2.5.1' is not a number") == 0);
    ENSURE(expect_tape_error("init u=\n", "t.tape:1: u: missing number") == 0);
    ENSURE(expect_tape_error("init\n1 rudder=nan\n",
                             "t.tape:2: rudder: 'nan' is not a finite number (NaN or inf)") == 0);
    ENSURE(expect_tape_error("init\ninf rudder=1\n",
                             "t.tape:2: time: 'inf' is not a finite number (NaN or inf)") == 0);
    ENSURE(expect_tape_error("init\n1x rudder=1\n", "t.tape:2: time: '1x' is not a number") == 0);
    ENSURE(expect_tape_error("init\n5 rudder=1\n# c\n4 rudder=2\n",
                             "t.tape:4: time 4 is before 5 on line 2 (times must not decrease)") ==
           0);
    ENSURE(expect_tape_error("# only comments\n\n",
                             "t.tape: missing 'init' line (a tape starts with its initial "
                             "state)") == 0);
    ENSURE(expect_tape_error("", "t.tape: missing 'init' line (a tape starts with its initial "
                                 "state)") == 0);
    ENSURE(expect_tape_error("# c\n1 rudder=2\ninit\n",
                             "t.tape:2: the tape must start with an 'init' line (found '1')") ==
           0);
    ENSURE(expect_tape_error("end 5\n",
                             "t.tape:1: the tape must start with an 'init' line (found 'end')") ==
           0);
    ENSURE(expect_tape_error("init\n1 rudder=1\ninit u=1\n",
                             "t.tape:3: duplicate init (first on line 1)") == 0);
    ENSURE(expect_tape_error("init\nend 5\nend 6\n", "t.tape:3: duplicate end (first on line 2)") ==
           0);
    ENSURE(expect_tape_error("init\nend 5\n# fine\n\n6 rudder=1\n",
                             "t.tape:5: nothing but comments may follow 'end' (line 2)") == 0);
    ENSURE(expect_tape_error("init\n-1 rudder=1\n", "t.tape:2: negative time -1") == 0);
    ENSURE(expect_tape_error("init\nend -1\n", "t.tape:2: negative time -1") == 0);
    ENSURE(expect_tape_error("init\n7 rudder=1\nend 6\n",
                             "t.tape:3: end 6 is before the last change at 7 (line 2)") == 0);
    ENSURE(expect_tape_error("init\nend\n", "t.tape:2: end: missing number") == 0);
    ENSURE(expect_tape_error("init\nend 5 6\n", "t.tape:2: unexpected '6' after 'end 5'") == 0);
    ENSURE(expect_tape_error("init\n5 u=2\n",
                             "t.tape:2: 'u' may only be set on the init line (a change line sets "
                             "the actuator commands: rudder stern bow_port bow_stbd bow rpm)") ==
           0);
    ENSURE(expect_tape_error("init\n5 x=2\n",
                             "t.tape:2: 'x' may only be set on the init line (a change line sets "
                             "the actuator commands: rudder stern bow_port bow_stbd bow rpm)") ==
           0);
    ENSURE(expect_tape_error("init\n5 rudder 3\n", "t.tape:2: expected key=value, found "
                                                  "'rudder'") == 0);
    ENSURE(expect_tape_error("init\n5\n", "t.tape:2: a change line needs at least one key=value "
                                         "after its time") == 0);
    ENSURE(expect_tape_error("init\n5 rudder=1 rudder=2\n",
                             "t.tape:2: 'rudder' is set twice on this line") == 0);
    ENSURE(expect_tape_error("init\n5 bow_port=1 bow=2\n",
                             "t.tape:2: 'bow_port' is set twice on this line (bow= sets both bow "
                             "planes)") == 0);
    ENSURE(expect_tape_error("init\nrudder=2\n",
                             "t.tape:2: a change line starts with its time (found 'rudder=2')") ==
           0);
    ENSURE(expect_tape_error("init\nstop 5\n",
                             "t.tape:2: expected 'init', a time or 'end', found 'stop'") == 0);
    ENSURE(expect_tape_error("# auvsim tape 2\ninit\n",
                             "t.tape:1: tape format version 2 is not supported (this auvsim reads "
                             "version 1)") == 0);
    /* Equal times are fine. */
    ENSURE(tape_text("init\n5 rudder=1\n5 rudder=2\nend 5\n") == 0);
    dyn_tape_free(&g_tape);
    char path[512];
    tmp_path(path, sizeof path, "none.tape");
    ENSURE(dyn_tape_load(path, &g_tape, &g_err) == -1);
    ENSURE(strncmp(g_err.msg, path, strlen(path)) == 0 && strstr(g_err.msg, "cannot open"));
    return 0;
}

/* A command stamped t acts from the first step that starts at or after t:
 * with dt = 0.01 an event at 5.0 applies at step 500, not 499, whether the
 * step's start is computed as n dt or accumulated. */
static int test_tape_player_timing(void)
{
    ENSURE(tape_text("init rudder=1 rpm=100\n5.0 rudder=10\n5.0 bow=2\n5.0 rudder=12\n"
                     "7.03 rpm=900\nend 10\n") == 0);
    for (int mode = 0; mode < 2; mode++) {
        const double dt = 0.01;
        dyn_tape_player p;
        dyn_tape_player_init(&p, &g_tape);
        dyn_command cmd = g_tape.init_cmd;
        ENSURE(cmd.act[DYN_ACT_RUDDER] == 1 * DEG && cmd.act[DYN_ACT_RPM] == 100);
        int first5 = -1, first7 = -1;
        double t = 0;
        for (int n = 0; n <= 1000; n++) {
            if (mode == 0)
                t = n * dt;
            int applied = dyn_tape_player_advance(&p, t, dt, &cmd);
            if (applied && first5 < 0) {
                first5 = n;
                ENSURE(applied == 4); /* rudder, bow port, bow stbd, rudder */
                ENSURE(cmd.act[DYN_ACT_RUDDER] == 12 * DEG); /* file order: last wins */
                ENSURE(cmd.act[DYN_ACT_BOW_PORT] == 2 * DEG &&
                       cmd.act[DYN_ACT_BOW_STBD] == 2 * DEG);
            } else if (applied && first7 < 0) {
                first7 = n;
                ENSURE(applied == 1 && cmd.act[DYN_ACT_RPM] == 900);
            } else {
                ENSURE(applied == 0);
            }
            if (mode == 1)
                t += dt;
        }
        ENSURE(first5 == 500);
        ENSURE(first7 == 703);
        ENSURE(p.next == g_tape.event_count);
    }
    dyn_tape_free(&g_tape);
    return 0;
}

static int test_tape_writer_round_trip(void)
{
    char path[512];
    tmp_path(path, sizeof path, "rec.tape");
    dyn_state s = dyn_state_zero();
    s.pos[0] = 12.5;
    s.pos[2] = 10;
    s.nu[0] = 2.5;
    s.nu[4] = 0.01;
    dyn_state_set_euler(&s, 0.1, -0.2, 2.0);
    s.act[DYN_ACT_RUDDER] = 3 * DEG;
    s.act[DYN_ACT_RPM] = 1989.4368;
    dyn_tape_writer w;
    remove(path);
    ENSURE(dyn_tape_writer_open(&w, path, "NPS AUV II", &s, &g_err) == 0);
    dyn_command cmd;
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        cmd.act[a] = s.act[a];
    ENSURE(dyn_tape_writer_command(&w, 0.5, &cmd) == 0); /* no change: no line */
    cmd.act[DYN_ACT_RUDDER] = 15 * DEG;
    ENSURE(dyn_tape_writer_command(&w, 5.0, &cmd) == 0);
    /* Flushed per line into a temporary file beside the target (readable
     * before the writer closes, after a crash too); the target appears
     * only when the recording closes. */
    char *mid = read_all(w.out.tmp, NULL);
    ENSURE(mid && strstr(mid, "\n5 rudder=15\n") != NULL);
    free(mid);
    ENSURE(access(path, F_OK) != 0);
    cmd.act[DYN_ACT_STERN] = 0.1;
    cmd.act[DYN_ACT_BOW_PORT] = -2 * DEG;
    cmd.act[DYN_ACT_BOW_STBD] = -2 * DEG;
    cmd.act[DYN_ACT_RPM] = 1200;
    ENSURE(dyn_tape_writer_command(&w, 5.01, &cmd) == 0);
    cmd.act[DYN_ACT_RUDDER] = -60 * DEG;
    ENSURE(dyn_tape_writer_command(&w, 3.0, &cmd) == 0); /* times never decrease */
    ENSURE(dyn_tape_writer_close(&w, 60) == 0);
    char *text = read_all(path, NULL);
    ENSURE(text != NULL);
    ENSURE(strncmp(text, "# auvsim tape 1\n", 16) == 0);
    ENSURE(strstr(text, "# vehicle: NPS AUV II\n") != NULL);
    ENSURE(strstr(text, "# recorded by auvsim " AUVSIM_VERSION "\n") != NULL);
    if (!strstr(text, "\nend 60\n"))
        fprintf(stderr, "%s", text);
    ENSURE(strstr(text, "\nend 60\n") != NULL);
    ENSURE(strstr(text, "\ninit x=12.5 z=10 phi=") != NULL);
    ENSURE(strstr(text, "\n5.01 stern=") != NULL && strstr(text, " rpm=1200\n") != NULL);
    ENSURE(strstr(text, "\n5.01 rudder=-60\n") != NULL);
    free(text);
    ENSURE(dyn_tape_load(path, &g_tape, &g_err) == 0);
    const dyn_state *r = &g_tape.init;
    for (int i = 0; i < 3; i++)
        ENSURE(r->pos[i] == s.pos[i]);
    for (int i = 0; i < 6; i++)
        ENSURE_NEAR(r->nu[i], s.nu[i], 1e-15);
    for (int i = 0; i < 4; i++)
        ENSURE_NEAR(r->quat[i], s.quat[i], 1e-14);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        ENSURE(r->act[a] == s.act[a]); /* degrees written to read back exactly */
    ENSURE(g_tape.event_count == 6);
    ENSURE(g_tape.events[0].t == 5.0 && g_tape.events[0].key == DYN_ACT_RUDDER);
    ENSURE(g_tape.events[5].t == 5.01 && g_tape.events[5].value == -60 * DEG);
    ENSURE_NEAR(g_tape.events[0].value, 15 * DEG, 1e-15);
    ENSURE(g_tape.events[1].t == 5.01 && g_tape.events[1].key == DYN_ACT_STERN);
    ENSURE(g_tape.events[1].value == 0.1 && g_tape.events[0].value == 15 * DEG);
    ENSURE_NEAR(g_tape.events[3].value, -2 * DEG, 1e-15);
    ENSURE(g_tape.events[4].key == DYN_ACT_RPM && g_tape.events[4].value == 1200);
    ENSURE(g_tape.has_end && g_tape.end == 60);
    dyn_tape_free(&g_tape);
    /* A writer that cannot create its file says where. */
    tmp_path(path, sizeof path, "no/dir/rec.tape");
    ENSURE(dyn_tape_writer_open(&w, path, "x", &s, &g_err) == -1);
    ENSURE(strncmp(g_err.msg, path, strlen(path)) == 0);
    return 0;
}

/* A state met mid-flight (an attitude, rates and fin states that no decimal
 * degrees give back exactly): dyn_tape_init_as_read moves it by at most a
 * few ulps to one that a tape's init line carries exactly (the attitude as
 * qw qx qy qz when its Euler angles do not give it back), so that a
 * recording started from it replays bit for bit (the window's Record); a
 * level state at rest is `init` alone. */
static int test_tape_init_as_read(void)
{
    char path[512];
    tmp_path(path, sizeof path, "mid.tape");
    int moved = 0, with_q = 0;
    for (int k = 0; k < 40; k++) {
        dyn_state s = dyn_state_zero();
        const double q[4] = {0.9 + 0.005 * k, 0.1 - 0.0007 * k, -0.2 + 0.0003 * k, 0.3};
        const double qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int i = 0; i < 4; i++)
            s.quat[i] = q[i] / qn;
        s.pos[2] = 7.123456789 + k;
        for (int i = 0; i < 6; i++)
            s.nu[i] = 0.0123456789 * (i + 1) * (k + 1) / 7.0;
        for (int a = 0; a < DYN_ACT_RPM; a++)
            s.act[a] = 0.00123456789 * (a + 1) * (k + 3) / 3.0;
        s.act[DYN_ACT_RPM] = 1234.56789 + k;
        dyn_state r;
        ENSURE(dyn_tape_init_as_read(&s, &r) == 0);
        moved += memcmp(&r, &s, sizeof s) != 0;
        const double *a = (const double *)&s, *b = (const double *)&r;
        for (size_t i = 0; i < sizeof s / sizeof *a; i++)
            ENSURE(fabs(a[i] - b[i]) <= 1e-15 * fmax(1, fabs(a[i])));
        dyn_tape_writer w;
        ENSURE(dyn_tape_writer_open(&w, path, "v", &r, &g_err) == 0);
        ENSURE(dyn_tape_writer_close(&w, 1) == 0);
        char *text = read_all(path, NULL);
        ENSURE(text);
        with_q += strstr(text, " qw=") != NULL;
        free(text);
        ENSURE(dyn_tape_load(path, &g_tape, &g_err) == 0);
        const int same = memcmp(&g_tape.init, &r, sizeof r) == 0;
        dyn_tape_free(&g_tape);
        ENSURE(same);
    }
    ENSURE(moved > 0); /* the states written as they were would not have read back */
    ENSURE(with_q > 0); /* attitudes that their Euler angles do not give back */
    dyn_state rest = dyn_state_zero();
    dyn_tape_writer w;
    ENSURE(dyn_tape_writer_open(&w, path, "v", &rest, &g_err) == 0);
    ENSURE(dyn_tape_writer_close(&w, 1) == 0);
    char *text = read_all(path, NULL);
    ENSURE(text && strstr(text, "\ninit\nend 1\n") != NULL);
    free(text);
    return 0;
}

static int test_tape_push_grows(void)
{
    dyn_tape t;
    memset(&t, 0, sizeof t);
    for (int i = 0; i < 1000; i++)
        ENSURE(dyn_tape_push(&t, i * 0.1, DYN_ACT_RPM, i, i + 1) == 0);
    ENSURE(t.event_count == 1000 && t.events[999].value == 999 && t.events[999].line == 1000);
    ENSURE_NEAR(dyn_tape_duration(&t), 99.9 + 10, 1e-12);
    dyn_tape_free(&t);
    ENSURE(t.events == NULL && t.event_count == 0);
    return 0;
}

const test_case test_dynamics_io_cases[] = {
    {"vehicle_mini_loads_with_defaults", test_vehicle_mini_loads_with_defaults},
    {"vehicle_accepts_c_header_forms", test_vehicle_accepts_c_header_forms},
    {"vehicle_default_file_values", test_vehicle_default_file_values},
    {"vehicle_default_file_is_c", test_vehicle_default_file_is_c},
    {"vehicle_builtin_default_is_the_file", test_vehicle_builtin_default_is_the_file},
    {"vehicle_error_unknown_name", test_vehicle_error_unknown_name},
    {"vehicle_error_duplicate", test_vehicle_error_duplicate},
    {"vehicle_error_not_a_number", test_vehicle_error_not_a_number},
    {"vehicle_error_nan_inf", test_vehicle_error_nan_inf},
    {"vehicle_error_missing_names", test_vehicle_error_missing_names},
    {"vehicle_error_list_vs_number", test_vehicle_error_list_vs_number},
    {"vehicle_error_stations", test_vehicle_error_stations},
    {"vehicle_error_physical", test_vehicle_error_physical},
    {"vehicle_error_unterminated", test_vehicle_error_unterminated},
    {"vehicle_error_not_a_define", test_vehicle_error_not_a_define},
    {"vehicle_load_missing_file", test_vehicle_load_missing_file},
    {"vehicle_round_trip_byte_for_byte", test_vehicle_round_trip_byte_for_byte},
    {"vehicle_edit_saved_in_place", test_vehicle_edit_saved_in_place},
    {"vehicle_absent_names_appended", test_vehicle_absent_names_appended},
    {"vehicle_save_new_lists_and_no_doc", test_vehicle_save_new_lists_and_no_doc},
    {"vehicle_save_shortest_numbers", test_vehicle_save_shortest_numbers},
    {"vehicle_save_failure_leaves_old_file", test_vehicle_save_failure_leaves_old_file},
    {"vehicle_save_keeps_mode", test_vehicle_save_keeps_mode},
    {"tape_interfaces_example", test_tape_interfaces_example},
    {"tape_init_keys_and_comments", test_tape_init_keys_and_comments},
    {"tape_errors", test_tape_errors},
    {"tape_player_timing", test_tape_player_timing},
    {"tape_writer_round_trip", test_tape_writer_round_trip},
    {"tape_init_as_read", test_tape_init_as_read},
    {"tape_push_grows", test_tape_push_grows},
    {NULL, NULL},
};
