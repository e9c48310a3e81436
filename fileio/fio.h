/* SPDX-License-Identifier: MIT
 * fio.h: auvsim's file-output module, the contract. Every file auvsim writes
 * (CSV, event logs, OBJ meshes, tapes, grids, PNGs, vehicle files) goes
 * through a temporary file beside its target that is renamed over the target
 * only once everything was written and closed without error: a failed write
 * (a full disk, `ulimit -f`, a crash) never leaves a half-written file under
 * the asked name, and an older file there stays as it was. Also the one
 * place that makes text from input files safe to print in a message.
 *
 * Conventions: functions return 0 on success and -1 with errno set on
 * failure; no function prints. Re-entrant; no global state.
 */
#ifndef AUVSIM_FIO_H
#define AUVSIM_FIO_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An output file being written. Write through `f`; then fio_commit (keep it)
 * or fio_abort (throw it away). */
typedef struct fio_file {
    FILE *f;    /* the temporary file, open for writing */
    char *path; /* the target name (a copy) */
    char *tmp;  /* the temporary name: ".NAME.XXXXXX" in the target's directory */
} fio_file;

/* Create the temporary file beside `path` (the same directory, so that the
 * rename is atomic). It gets the permissions of an existing file at path,
 * else rw-r--r--. */
int fio_open(fio_file *w, const char *path);
/* Flush, fsync, close and rename over the target. On failure the temporary
 * file is removed, the target is untouched, errno says why. */
int fio_commit(fio_file *w);
/* Close and remove the temporary file; the target is untouched. Safe on a
 * zeroed or already finished fio_file. */
void fio_abort(fio_file *w);

/* Copy src into dst (size bytes, always terminated) with control bytes
 * escaped, so that a message quoting an input file is one printable line:
 * newline, CR and tab as \n \r \t, other bytes below 0x20 and 0x7f as \xHH.
 * Truncates at a whole escape. Returns the length written. */
size_t fio_escape(char *dst, size_t size, const char *src);

#ifdef __cplusplus
}
#endif
#endif
