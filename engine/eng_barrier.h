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



/* An event: a generation number that one thread bumps and others wait to
 * see change. Waiters spin up to spin_ns, then sleep on a futex. */
typedef struct eng_event {
    _Alignas(64) _Atomic uint32_t gen;
    _Atomic uint32_t sleepers;
    int spin;
} eng_event;

void eng_event_init(eng_event *e, int spin_ns);
void eng_event_post(eng_event *e);
/* Returns the generation seen once it differs from `seen`. */
uint32_t eng_event_wait(eng_event *e, uint32_t seen);

/* A counter that threads arrive at and one thread waits on until it reaches
 * a target; reset by the waiter between rounds. */
typedef struct eng_count {
    _Alignas(64) _Atomic uint32_t n;
    _Atomic uint32_t sleeping;
    uint32_t target;
    int spin;
} eng_count;

void eng_count_init(eng_count *c, uint32_t target, int spin_ns);
void eng_count_arrive(eng_count *c);
void eng_count_wait(eng_count *c);
void eng_count_reset(eng_count *c);

#endif
