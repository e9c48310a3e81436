/* SPDX-License-Identifier: MIT
 * A sense-reversing barrier that spins briefly, then sleeps on a futex.
 *
 * Why not pthread_barrier_wait: on this 2-core machine a pthread barrier
 * round with 7 threads costs 12-25 us (shared/docs/platform.md), and pure
 * spinning with more threads than cores costs milliseconds (a spinner holds
 * the core the last arriver needs). Spinning a bounded number of times when
 * threads <= cores, and going to sleep at once otherwise, keeps both cases
 * cheap. The last arriver wakes sleepers only when there are any. */
#ifndef AUVSIM_ENG_BARRIER_H
#define AUVSIM_ENG_BARRIER_H

#include <stdatomic.h>
#include <stdint.h>

typedef struct eng_barrier {
    _Alignas(64) _Atomic uint32_t arrived;
    _Alignas(64) _Atomic uint32_t generation;
    _Atomic uint32_t sleepers;
    uint32_t count;
    int spin; /* nanoseconds to spin before sleeping (0: sleep at once) */
} eng_barrier;

void eng_barrier_init(eng_barrier *b, uint32_t count, int spin_ns);
/* Returns once all `count` threads have called it for this round. */
void eng_barrier_wait(eng_barrier *b);

#endif
