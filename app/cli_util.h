/* SPDX-License-Identifier: MIT
 * Shared helpers of the auvsim program's subcommands: flag parsing with the
 * exit codes of shared/docs/interfaces.md (0 ok, 1 bad input file, 2 usage,
 * 3 no display). */
#ifndef AUVSIM_CLI_UTIL_H
#define AUVSIM_CLI_UTIL_H

#include "eng.h"
#include "fio.h"

#include <stdio.h>

enum { CLI_OK = 0, CLI_BAD_INPUT = 1, CLI_USAGE = 2, CLI_NO_DISPLAY = 3 };

/* One flag of a subcommand. `value` receives the flag's argument (or "1" for
 * a switch) when it is given; it is left alone otherwise. */
typedef struct cli_flag {
    const char *name;  /* "--dt" */
    const char *arg;   /* "S" for flags with a value, NULL for switches */
    const char **value;
    const char *help;
} cli_flag;

/* Parse argv[first..argc-1] against flags; positionals (arguments not
 * starting with "--") go to pos[] (at most max_pos). `--help` prints the
 * usage (`usage` line, then the flag table) on stdout and returns -1 (the
 * caller exits 0). An unknown flag, a missing value or too many positionals
 * prints a message and the usage on stderr and returns CLI_USAGE. */
int cli_parse(int argc, char **argv, int first, const char *usage, const cli_flag *flags,
              int nflags, const char **pos, int max_pos, int *npos);
void cli_print_usage(FILE *f, const char *usage, const cli_flag *flags, int nflags);

/* Numbers from flags: a clear message and -1 when text is not a finite
 * number (or not a positive integer for cli_int). */
int cli_double(const char *flag, const char *text, double *out);
int cli_int(const char *flag, const char *text, long *out);
/* --workers of run and mission: NULL or "auto" is the engine's choice (-1,
 * ENG_MODE_AUTO); N, 0 to 255, is N workers, serial for 0 and the equations
 * split otherwise. Anything else: "CMD: --workers ..." on stderr and -1. */
int cli_workers(const char *cmd, const char *text, long *workers, eng_mode *mode);
/* A comma-separated list "A,B[,C...]" of min to max finite numbers into
 * out[0..max) (nothing else: no blank item, no trailing comma). Returns the
 * count, or -1 printing nothing: the caller says what the list should be
 * (--current, --dis-origin). out[] past the count is left alone. */
int cli_doubles(const char *text, double *out, int min, int max);

/* Load the vehicle file at path (NULL: the built-in vehicles/nps_auv2.h)
 * into *v. On error prints "file:line: message" and returns -1. A file that
 * leaves coefficients out loads with them at their defaults (0 for most):
 * that is said once on stderr, "file: warning: N names not in the file, left
 * at their defaults: ...", so that a typo or a forgotten line is not silent. */
struct dyn_vehicle;
int cli_load_vehicle(const char *cmd, const char *path, struct dyn_vehicle *v);

/* An output file of a command: '-' is stdout, written as it goes; a NULL
 * path is no output (f stays NULL); any other path is a fileio fio_file (a
 * temporary file beside it, renamed into place by cli_out_close(keep = 1)
 * only when everything was written), so that a failed run leaves nothing
 * half-written under the asked name. cli_out_open writes `header` and
 * returns -1 with a message when the file cannot be created; cli_out_close
 * returns -1 with "FILE: write failed: reason" when writing, closing or
 * renaming failed (and removes the temporary file, as it does when keep is
 * 0). */
typedef struct cli_out {
    const char *path;
    fio_file out;
    FILE *f;
} cli_out;
int cli_out_open(cli_out *o, const char *path, const char *header);
int cli_out_close(cli_out *o, int keep);

/* Subcommands (each in its own cmd_*.c): argv[0] is the subcommand name. */
int cmd_run(int argc, char **argv);
int cmd_demo(int argc, char **argv);
int cmd_vehicle(int argc, char **argv);
int cmd_terrain(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_pilot(int argc, char **argv);
int cmd_stress(int argc, char **argv);
int cmd_mission(int argc, char **argv);
int cmd_dis(int argc, char **argv);

#endif
