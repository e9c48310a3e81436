/* SPDX-License-Identifier: MIT
 * Internal to gnc/: the one reader of a mission line's key=value words
 * (gnc_mission.c, gnc_navmission.c and gnc_factors.c read their items
 * through it, so that every item says the same things the same way). The
 * messages carry no "file:line: " prefix: each parser adds its own. */
#ifndef AUVSIM_GNC_KV_H
#define AUVSIM_GNC_KV_H

#include <stddef.h>

/* One key an item allows. Initialised as {key} for a number or {key, 1}
 * for a word; `have`, `num` and `str` are what the line gave. */
typedef struct gnc_kv {
    const char *key;
    int is_word; /* 1: the value is a word (str), else a finite number (num) */
    int have;
    double num;
    const char *str;
} gnc_kv;

/* A finite number and nothing after it; 0, or -1 (out untouched). */
int gnc_kv_number(const char *s, double *out);

/* Words from..n-1 of `item` (keys[i], and vals[i], NULL for a bare word)
 * into kv[0..nkv): each key one of kv's, at most once, a number unless
 * is_word. 0, or -1 with the message in msg ("goto: unknown key 'q'
 * (known: x y z ...)", "...: 'w' is not key=value", "...: x given twice",
 * "...: x='1e999' is not a finite number"). */
int gnc_kv_take(const char *item, int n, char *const *keys, char *const *vals, int from,
                gnc_kv *kv, int nkv, char *msg, size_t cap);

/* The entry of `key` in kv, or NULL. */
gnc_kv *gnc_kv_get(gnc_kv *kv, int nkv, const char *key);

/* 0 when `key` was given, else -1 with "item: key= is required" in msg. */
int gnc_kv_need(const char *item, gnc_kv *kv, int nkv, const char *key, char *msg, size_t cap);

#endif
