/* SPDX-License-Identifier: MIT
 * auvsim vehicle: check a vehicle file, write it back through the saver, or
 * edit coefficients by name (docs/vehicle-files.md). */
#include "cli_util.h"

#include "dyn.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char vehicle_usage[] =
    "auvsim vehicle check F | save F OUT | set F NAME=VALUE... --out OUT\n"
    "\n"
    "  check F          validate the vehicle file F: print its name, mass, stations,\n"
    "                   mass matrix, condition number and the names it left defaulted\n"
    "  save F OUT       load F and write it to OUT through the saver (an unchanged\n"
    "                   file comes out byte for byte the same)\n"
    "  set F NAME=VALUE... --out OUT\n"
    "                   (extension) change parameters by name, e.g. Xpp=0.007 T_FIN=0.2\n"
    "                   VEHICLE_NAME=\"My AUV\", and save to OUT (may be F itself): only\n"
    "                   the values change, comments and layout are kept\n"
    "\n"
    "exit codes: 0 ok, 1 bad vehicle file or failed save, 2 usage";

static void print_vehicle_usage(FILE *f) { fprintf(f, "usage: %s\n", vehicle_usage); }

/* The prologue the three subcommands share: the file loaded with its
 * document (for saving back), or its error printed. 0, or CLI_BAD_INPUT. */
typedef struct loaded_vehicle {
    dyn_vehicle *v;
    dyn_vehicle_doc *doc;
} loaded_vehicle;

static int load_vehicle(const char *path, loaded_vehicle *lv)
{
    lv->doc = NULL;
    lv->v = malloc(sizeof *lv->v);
    if (!lv->v) {
        fprintf(stderr, "%s: out of memory\n", path);
        return CLI_BAD_INPUT;
    }
    dyn_error err;
    if (dyn_vehicle_load(path, lv->v, &lv->doc, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        free(lv->v);
        lv->v = NULL;
        return CLI_BAD_INPUT;
    }
    return 0;
}

static void free_vehicle(loaded_vehicle *lv)
{
    dyn_vehicle_doc_free(lv->doc);
    free(lv->v);
}

static int vehicle_check(int argc, char **argv)
{
    const char *usage = "auvsim vehicle check F   (validate a vehicle file and describe it)";
    const char *pos[1];
    int npos = 0;
    int rc = cli_parse(argc, argv, 1, usage, NULL, 0, pos, 1, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc != 0)
        return rc;
    if (npos != 1) {
        fprintf(stderr, "auvsim vehicle check: needs the vehicle file\n");
        cli_print_usage(stderr, usage, NULL, 0);
        return CLI_USAGE;
    }
    loaded_vehicle lv;
    if (load_vehicle(pos[0], &lv) != 0)
        return CLI_BAD_INPUT;
    const dyn_vehicle *v = lv.v;
    printf("%s: ok\n", pos[0]);
    printf("name: %s\n", v->name[0] ? v->name : "(none: VEHICLE_NAME not set)");
    printf("mass: %.3f kg (W %g N, B %g N, g %g m/s^2)\n", v->mass, v->p[DYN_P_W], v->p[DYN_P_B],
           v->p[DYN_P_g]);
    printf("length: %g m\n", v->p[DYN_P_L]);
    printf("stations: %d (x from %g to %g m)\n", v->station_count, v->station_x[0],
           v->station_x[v->station_count - 1]);
    printf("mass matrix M = M_RB + M_A:\n");
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j < 6; j++)
            printf("%s%12.3f", j ? " " : "  ", v->mass_matrix[i][j]);
        printf("\n");
    }
    printf("condition number (1-norm): %.6g\n", v->mass_cond);
    char buf[4096];
    int n = dyn_vehicle_doc_defaulted(lv.doc, buf, sizeof buf);
    if (n == 0)
        printf("defaulted: none\n");
    else
        printf("defaulted (%d): %s\n", n, buf);
    free_vehicle(&lv);
    return CLI_OK;
}

static int vehicle_save(int argc, char **argv)
{
    const char *usage = "auvsim vehicle save F OUT   (load F, write it to OUT through the saver)";
    const char *pos[2];
    int npos = 0;
    int rc = cli_parse(argc, argv, 1, usage, NULL, 0, pos, 2, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc != 0)
        return rc;
    if (npos != 2) {
        fprintf(stderr, "auvsim vehicle save: needs the vehicle file and the output file\n");
        cli_print_usage(stderr, usage, NULL, 0);
        return CLI_USAGE;
    }
    loaded_vehicle lv;
    if (load_vehicle(pos[0], &lv) != 0)
        return CLI_BAD_INPUT;
    dyn_error err;
    rc = CLI_OK;
    if (dyn_vehicle_save(lv.doc, lv.v, pos[1], &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        rc = CLI_BAD_INPUT;
    }
    free_vehicle(&lv);
    return rc;
}

static int vehicle_set(int argc, char **argv)
{
    const char *usage = "auvsim vehicle set F NAME=VALUE... --out OUT   (change parameters by "
                        "name and save)";
    const char *out = NULL;
    const cli_flag flags[] = {
        {"--out", "OUT", &out, "where to write the edited file (may be F itself); required"}};
    enum { MAX_SET = 256 };
    const char *pos[MAX_SET + 1];
    int npos = 0;
    int rc = cli_parse(argc, argv, 1, usage, flags, 1, pos, MAX_SET + 1, &npos);
    if (rc < 0)
        return CLI_OK;
    if (rc != 0)
        return rc;
    if (npos < 2 || !out) {
        fprintf(stderr, "auvsim vehicle set: needs the vehicle file, at least one NAME=VALUE "
                        "and --out OUT\n");
        cli_print_usage(stderr, usage, flags, 1);
        return CLI_USAGE;
    }
    loaded_vehicle lv;
    if (load_vehicle(pos[0], &lv) != 0)
        return CLI_BAD_INPUT;
    dyn_vehicle *v = lv.v;
    dyn_error err;
    rc = CLI_OK;
    for (int i = 1; i < npos && rc == CLI_OK; i++) {
        const char *eq = strchr(pos[i], '=');
        if (!eq || eq == pos[i]) {
            fprintf(stderr, "auvsim vehicle set: expected NAME=VALUE, found '%s'\n", pos[i]);
            rc = CLI_USAGE;
            break;
        }
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(eq - pos[i]), pos[i]);
        if (strcmp(name, "VEHICLE_NAME") == 0) {
            snprintf(v->name, sizeof v->name, "%s", eq + 1);
            continue;
        }
        if (dyn_param_find(name) == DYN_PARAM_COUNT) {
            /* dyn_vehicle_set words the unknown name with a did-you-mean. */
            dyn_vehicle_set(v, name, 0, &err);
            fprintf(stderr, "auvsim vehicle set: %s\n", err.msg);
            rc = CLI_USAGE;
            break;
        }
        double value = 0;
        if (cli_double(name, eq + 1, &value) != 0) {
            rc = CLI_USAGE;
            break;
        }
        if (dyn_vehicle_set(v, name, value, &err) != 0) {
            fprintf(stderr, "auvsim vehicle set: %s=%s: %s\n", name, eq + 1, err.msg);
            rc = CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK && dyn_vehicle_save(lv.doc, v, out, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        rc = CLI_BAD_INPUT;
    }
    free_vehicle(&lv);
    return rc;
}

int cmd_vehicle(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "auvsim vehicle: needs a subcommand\n");
        print_vehicle_usage(stderr);
        return CLI_USAGE;
    }
    const char *sub = argv[1];
    if (strcmp(sub, "--help") == 0 || strcmp(sub, "-h") == 0 || strcmp(sub, "help") == 0) {
        print_vehicle_usage(stdout);
        return CLI_OK;
    }
    if (strcmp(sub, "check") == 0)
        return vehicle_check(argc - 1, argv + 1);
    if (strcmp(sub, "save") == 0)
        return vehicle_save(argc - 1, argv + 1);
    if (strcmp(sub, "set") == 0)
        return vehicle_set(argc - 1, argv + 1);
    if (strncmp(sub, "--", 2) == 0)
        fprintf(stderr, "auvsim vehicle: unknown option '%s'\n", sub);
    else
        fprintf(stderr, "auvsim vehicle: unknown subcommand '%s'\n", sub);
    print_vehicle_usage(stderr);
    return CLI_USAGE;
}
