/* SPDX-License-Identifier: MIT */
#include "cli_util.h"
#include "fio.h"
#include "dyn.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void cli_print_usage(FILE *f, const char *usage, const cli_flag *flags, int nflags)
{
    fprintf(f, "usage: %s\n", usage);
    if (nflags > 0)
        fprintf(f, "\noptions:\n");
    for (int i = 0; i < nflags; i++) {
        char left[64];
        snprintf(left, sizeof left, "%s%s%s", flags[i].name, flags[i].arg ? " " : "",
                 flags[i].arg ? flags[i].arg : "");
        fprintf(f, "  %-22s %s\n", left, flags[i].help);
    }
    fprintf(f, "  %-22s %s\n", "--help", "show this help and exit");
}

int cli_parse(int argc, char **argv, int first, const char *usage, const cli_flag *flags,
              int nflags, const char **pos, int max_pos, int *npos)
{
    *npos = 0;
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            cli_print_usage(stdout, usage, flags, nflags);
            return -1;
        }
        if (strncmp(a, "--", 2) == 0) {
            /* Accept both "--flag value" and "--flag=value". */
            const char *eq = strchr(a, '=');
            size_t nlen = eq ? (size_t)(eq - a) : strlen(a);
            int found = -1;
            for (int k = 0; k < nflags; k++)
                if (strlen(flags[k].name) == nlen && strncmp(flags[k].name, a, nlen) == 0)
                    found = k;
            if (found < 0) {
                fprintf(stderr, "auvsim: unknown option '%.*s'\n", (int)nlen, a);
                cli_print_usage(stderr, usage, flags, nflags);
                return CLI_USAGE;
            }
            if (flags[found].arg) {
                const char *val = eq ? eq + 1 : (i + 1 < argc ? argv[++i] : NULL);
                if (!val) {
                    fprintf(stderr, "auvsim: option '%s' needs a value (%s)\n", flags[found].name,
                            flags[found].arg);
                    cli_print_usage(stderr, usage, flags, nflags);
                    return CLI_USAGE;
                }
                *flags[found].value = val;
            } else {
                if (eq) {
                    fprintf(stderr, "auvsim: option '%s' takes no value\n", flags[found].name);
                    return CLI_USAGE;
                }
                *flags[found].value = "1";
            }
            continue;
        }
        if (*npos >= max_pos) {
            fprintf(stderr, "auvsim: unexpected argument '%s'\n", a);
            cli_print_usage(stderr, usage, flags, nflags);
            return CLI_USAGE;
        }
        pos[(*npos)++] = a;
    }
    return 0;
}

int cli_double(const char *flag, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        fprintf(stderr, "auvsim: %s: '%s' is not a finite number\n", flag, text);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_doubles(const char *text, double *out, int min, int max)
{
    int n = 0;
    const char *p = text;
    for (;;) {
        char *end = NULL;
        errno = 0;
        const double v = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v) || n == max)
            return -1;
        out[n++] = v;
        p = end;
        if (*p == '\0')
            return n >= min ? n : -1;
        if (*p != ',')
            return -1;
        p++;
    }
}

int cli_int(const char *flag, const char *text, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || v < 0) {
        fprintf(stderr, "auvsim: %s: '%s' is not a non-negative integer\n", flag, text);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_workers(const char *cmd, const char *text, long *workers, eng_mode *mode)
{
    *mode = ENG_MODE_AUTO;
    *workers = -1;
    if (!text || strcmp(text, "auto") == 0)
        return 0;
    if (cli_int("--workers", text, workers))
        return -1;
    if (*workers > 255) {
        fprintf(stderr, "%s: --workers %ld: at most 255\n", cmd, *workers);
        return -1;
    }
    *mode = *workers == 0 ? ENG_MODE_SERIAL : ENG_MODE_EQUATIONS;
    return 0;
}

int cli_load_vehicle(const char *cmd, const char *path, dyn_vehicle *v)
{
    dyn_error err;
    if (!path) {
        if (dyn_vehicle_load_or_default(NULL, v, &err) == 0)
            return 0;
        fprintf(stderr, "%s: the built-in vehicle: %s\n", cmd, err.msg);
        return -1;
    }
    dyn_vehicle_doc *doc = NULL;
    if (dyn_vehicle_load(path, v, &doc, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    char names[2048];
    const int n = dyn_vehicle_doc_defaulted(doc, names, sizeof names);
    if (n > 0)
        fprintf(stderr, "%s: warning: %d name%s not in the file, left at %s default%s: %s\n",
                path, n, n == 1 ? "" : "s", n == 1 ? "its" : "their", n == 1 ? "" : "s", names);
    dyn_vehicle_doc_free(doc);
    return 0;
}

int cli_out_open(cli_out *rf, const char *path, const char *header)
{
    memset(rf, 0, sizeof *rf);
    rf->path = path;
    if (!path)
        return 0;
    if (strcmp(path, "-") == 0) {
        rf->f = stdout;
    } else {
        if (fio_open(&rf->out, path) != 0) {
            fprintf(stderr, "%s: cannot write: %s\n", path, strerror(errno));
            return -1;
        }
        rf->f = rf->out.f;
    }
    fputs(header, rf->f);
    return 0;
}

/* keep: into place (fio_commit); otherwise the temporary file is removed.
 * Returns -1 when writing, closing or renaming failed. */
int cli_out_close(cli_out *rf, int keep)
{
    if (!rf->f)
        return 0;
    FILE *f = rf->f;
    rf->f = NULL;
    if (f == stdout) {
        if (fflush(stdout) == 0 && !ferror(stdout))
            return 0;
        fprintf(stderr, "%s: write failed: %s\n", "stdout", strerror(errno));
        return -1;
    }
    if (!keep) {
        fio_abort(&rf->out);
        return 0;
    }
    if (fio_commit(&rf->out) != 0) {
        fprintf(stderr, "%s: write failed: %s\n", rf->path, strerror(errno));
        return -1;
    }
    return 0;
}
