/* SPDX-License-Identifier: MIT
 * fio.c: outputs through a temporary file and a rename; message escaping. */
#include "fio.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int fio_open(fio_file *w, const char *path)
{
    memset(w, 0, sizeof *w);
    if (!path || !*path) {
        errno = ENOENT;
        return -1;
    }
    size_t plen = strlen(path);
    w->path = strdup(path);
    w->tmp = malloc(plen + 16);
    if (!w->path || !w->tmp) {
        fio_abort(w);
        errno = ENOMEM;
        return -1;
    }
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    snprintf(w->tmp, plen + 16, "%.*s.%s.XXXXXX", (int)dirlen, path, path + dirlen);
    int fd = mkstemp(w->tmp);
    if (fd < 0) {
        int e = errno;
        free(w->tmp);
        w->tmp = NULL;
        fio_abort(w);
        errno = e;
        return -1;
    }
    /* mkstemp makes the file rw-------: give it the old file's mode, or the
     * mode fopen(path, "w") would give a new file under the usual umask. */
    struct stat st;
    mode_t mode = stat(path, &st) == 0 ? (st.st_mode & 07777) : 0644;
    if (fchmod(fd, mode) != 0 || !(w->f = fdopen(fd, "w"))) {
        int e = errno;
        close(fd);
        fio_abort(w);
        errno = e;
        return -1;
    }
    return 0;
}

int fio_commit(fio_file *w)
{
    if (!w->f) {
        fio_abort(w);
        errno = EBADF;
        return -1;
    }
    int bad = fflush(w->f) != 0;
    int e = errno;
    if (!bad && ferror(w->f))
        bad = 1, e = EIO;
    if (!bad && fsync(fileno(w->f)) != 0 && errno != EINVAL && errno != EROFS)
        bad = 1, e = errno;
    if (fclose(w->f) != 0 && !bad)
        bad = 1, e = errno;
    w->f = NULL;
    if (!bad && rename(w->tmp, w->path) != 0)
        bad = 1, e = errno;
    if (bad) {
        fio_abort(w);
        errno = e;
        return -1;
    }
    free(w->tmp);
    free(w->path);
    w->tmp = w->path = NULL;
    return 0;
}

void fio_abort(fio_file *w)
{
    int e = errno;
    if (w->f)
        fclose(w->f);
    if (w->tmp)
        unlink(w->tmp);
    free(w->tmp);
    free(w->path);
    memset(w, 0, sizeof *w);
    errno = e;
}

size_t fio_escape(char *dst, size_t size, const char *src)
{
    if (size == 0)
        return 0;
    size_t n = 0;
    for (const unsigned char *p = (const unsigned char *)src; *p; p++) {
        char esc[8];
        size_t k;
        if (*p == '\n')
            k = (size_t)snprintf(esc, sizeof esc, "\\n");
        else if (*p == '\r')
            k = (size_t)snprintf(esc, sizeof esc, "\\r");
        else if (*p == '\t')
            k = (size_t)snprintf(esc, sizeof esc, "\\t");
        else if (*p < 0x20 || *p == 0x7f)
            k = (size_t)snprintf(esc, sizeof esc, "\\x%02x", *p);
        else
            esc[0] = (char)*p, esc[1] = '\0', k = 1;
        if (n + k >= size)
            break;
        memcpy(dst + n, esc, k);
        n += k;
    }
    dst[n] = '\0';
    return n;
}
