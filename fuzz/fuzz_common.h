/* SPDX-License-Identifier: MIT
 * fuzz_common.h: what the libFuzzer harnesses share: a scratch directory
 * for the loaders that read files, and a check that aborts (a finding) when
 * an invariant of a successful parse does not hold. */
#ifndef AUVSIM_FUZZ_COMMON_H
#define AUVSIM_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* A finding: print what broke and abort, so that libFuzzer saves the input. */
#define FUZZ_CHECK(cond)                                                                  \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond);  \
            abort();                                                                      \
        }                                                                                 \
    } while (0)

/* One scratch directory per process, removed at exit. */
static char fuzz_dir_path[64];

static inline void fuzz_dir_remove(void)
{
    static const char *const names[] = {"in.grid", "in.asc", "in.prj", "in.f32", "in.f32.hdr",
                                        "in.h", "out.h", "out.tape", "in.tape"};
    char p[128];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", fuzz_dir_path, names[i]);
        unlink(p);
    }
    rmdir(fuzz_dir_path);
}

static inline const char *fuzz_dir(void)
{
    if (!fuzz_dir_path[0]) {
        /* In memory where there is a tmpfs: a file per input is written. */
        snprintf(fuzz_dir_path, sizeof fuzz_dir_path, "%s/auvsim-fuzz-XXXXXX",
                 access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
        if (!mkdtemp(fuzz_dir_path)) {
            perror("mkdtemp");
            abort();
        }
        atexit(fuzz_dir_remove);
    }
    return fuzz_dir_path;
}

/* Write n bytes to NAME in the scratch directory; returns its path (static). */
static inline const char *fuzz_write(const char *name, const uint8_t *data, size_t n, char *path,
                              size_t size)
{
    snprintf(path, size, "%s/%s", fuzz_dir(), name);
    FILE *f = fopen(path, "wb");
    if (!f || (n && fwrite(data, 1, n, f) != n) || fclose(f) != 0) {
        perror(path);
        abort();
    }
    return path;
}

/* Split the input at its first NUL byte: [0, *a) and [*b, size). *b = size
 * when there is none. */
static inline void fuzz_split(const uint8_t *data, size_t size, size_t *a, size_t *b)
{
    const uint8_t *z = memchr(data, 0, size);
    *a = z ? (size_t)(z - data) : size;
    *b = z ? *a + 1 : size;
}

#endif
