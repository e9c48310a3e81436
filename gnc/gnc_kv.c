/* SPDX-License-Identifier: MIT
 * The mission lines' key=value reader (gnc_kv.h). */
#include "gnc_kv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gnc_kv_number(const char *s, double *out)
{
    if (!s || !*s)
        return -1;
    char *end;
    errno = 0;
    const double v = strtod(s, &end);
    if (*end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

gnc_kv *gnc_kv_get(gnc_kv *kv, int nkv, const char *key)
{
    for (int i = 0; i < nkv; i++)
        if (strcmp(kv[i].key, key) == 0)
            return &kv[i];
    return NULL;
}

/* "unknown key" lists the keys the item allows. */
static void known_keys(const gnc_kv *kv, int nkv, char *out, size_t cap)
{
    out[0] = '\0';
    for (int j = 0; j < nkv; j++) {
        const size_t len = strlen(out);
        snprintf(out + len, cap - len, "%s%s", j ? " " : "", kv[j].key);
    }
}

int gnc_kv_take(const char *item, int n, char *const *keys, char *const *vals, int from,
                gnc_kv *kv, int nkv, char *msg, size_t cap)
{
    for (int i = from; i < n; i++) {
        if (!vals[i]) {
            snprintf(msg, cap, "%s: '%s' is not key=value", item, keys[i]);
            return -1;
        }
        gnc_kv *k = gnc_kv_get(kv, nkv, keys[i]);
        if (!k) {
            char known[300];
            known_keys(kv, nkv, known, sizeof known);
            snprintf(msg, cap, "%s: unknown key '%s' (known: %s)", item, keys[i], known);
            return -1;
        }
        if (k->have) {
            snprintf(msg, cap, "%s: %s given twice", item, keys[i]);
            return -1;
        }
        k->have = 1;
        k->str = vals[i];
        if (!k->is_word && gnc_kv_number(vals[i], &k->num) != 0) {
            snprintf(msg, cap, "%s: %s='%s' is not a finite number", item, keys[i], vals[i]);
            return -1;
        }
    }
    return 0;
}

int gnc_kv_need(const char *item, gnc_kv *kv, int nkv, const char *key, char *msg, size_t cap)
{
    const gnc_kv *k = gnc_kv_get(kv, nkv, key);
    if (k && k->have)
        return 0;
    snprintf(msg, cap, "%s: %s= is required", item, key);
    return -1;
}
