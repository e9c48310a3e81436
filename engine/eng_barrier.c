/* SPDX-License-Identifier: MIT */
#define _GNU_SOURCE
#include "eng_barrier.h"

#include <linux/futex.h>
#include <limits.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

static void futex_wait(_Atomic uint32_t *addr, uint32_t expected)
{
    syscall(SYS_futex, (uint32_t *)addr, FUTEX_WAIT_PRIVATE, expected, NULL, NULL, 0);
}

static void futex_wake_all(_Atomic uint32_t *addr)
{
    syscall(SYS_futex, (uint32_t *)addr, FUTEX_WAKE_PRIVATE, INT_MAX, NULL, NULL, 0);
}

static inline void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

/* Spin while *addr == unwanted, for at most spin_ns nanoseconds (the clock
 * is read every 32 turns, ~26 ns, so the spin lasts the same on any CPU);
 * true when it changed. */
static int spin_for(_Atomic uint32_t *addr, uint32_t unwanted, int spin_ns)
{
    if (spin_ns <= 0)
        return 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (unsigned i = 1;; i++) {
        if (atomic_load_explicit(addr, memory_order_acquire) != unwanted)
            return 1;
        cpu_relax();
        if ((i & 31) == 0) {
            clock_gettime(CLOCK_MONOTONIC, &t1);
            long ns = (t1.tv_sec - t0.tv_sec) * 1000000000L + (t1.tv_nsec - t0.tv_nsec);
            if (ns > spin_ns)
                return 0;
        }
    }
}

void eng_barrier_init(eng_barrier *b, uint32_t count, int spin)
{
    atomic_init(&b->arrived, 0);
    atomic_init(&b->generation, 0);
    atomic_init(&b->sleepers, 0);
    b->count = count;
    b->spin = spin;
}

void eng_barrier_wait(eng_barrier *b)
{
    if (b->count <= 1)
        return;
    const uint32_t gen = atomic_load_explicit(&b->generation, memory_order_acquire);
    if (atomic_fetch_add_explicit(&b->arrived, 1, memory_order_acq_rel) + 1 == b->count) {
        /* Last to arrive: reset for the next round, then release everyone.
         * The seq_cst store and load order the release against a sleeper's
         * registration (see the waiter below). */
        atomic_store_explicit(&b->arrived, 0, memory_order_relaxed);
        atomic_store_explicit(&b->generation, gen + 1, memory_order_seq_cst);
        if (atomic_load_explicit(&b->sleepers, memory_order_seq_cst) > 0)
            futex_wake_all(&b->generation);
        return;
    }
    if (spin_for(&b->generation, gen, b->spin))
        return;
    /* Sleep. Registering as a sleeper before re-checking the generation
     * means the releaser either sees us (and wakes us) or stored the new
     * generation before our check (and FUTEX_WAIT returns at once). */
    atomic_fetch_add_explicit(&b->sleepers, 1, memory_order_seq_cst);
    while (atomic_load_explicit(&b->generation, memory_order_seq_cst) == gen)
        futex_wait(&b->generation, gen);
    atomic_fetch_sub_explicit(&b->sleepers, 1, memory_order_relaxed);
}

void eng_event_init(eng_event *e, int spin_ns)
{
    atomic_init(&e->gen, 0);
    atomic_init(&e->sleepers, 0);
    e->spin = spin_ns;
}

void eng_event_post(eng_event *e)
{
    atomic_fetch_add_explicit(&e->gen, 1, memory_order_seq_cst);
    if (atomic_load_explicit(&e->sleepers, memory_order_seq_cst) > 0)
        futex_wake_all(&e->gen);
}

uint32_t eng_event_wait(eng_event *e, uint32_t seen)
{
    if (!spin_for(&e->gen, seen, e->spin)) {
        atomic_fetch_add_explicit(&e->sleepers, 1, memory_order_seq_cst);
        while (atomic_load_explicit(&e->gen, memory_order_seq_cst) == seen)
            futex_wait(&e->gen, seen);
        atomic_fetch_sub_explicit(&e->sleepers, 1, memory_order_relaxed);
    }
    return atomic_load_explicit(&e->gen, memory_order_acquire);
}

void eng_count_init(eng_count *c, uint32_t target, int spin_ns)
{
    atomic_init(&c->n, 0);
    atomic_init(&c->sleeping, 0);
    c->target = target;
    c->spin = spin_ns;
}

void eng_count_arrive(eng_count *c)
{
    uint32_t now = atomic_fetch_add_explicit(&c->n, 1, memory_order_seq_cst) + 1;
    if (now == c->target && atomic_load_explicit(&c->sleeping, memory_order_seq_cst))
        futex_wake_all(&c->n);
}

void eng_count_wait(eng_count *c)
{
    if (c->spin > 0) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (unsigned i = 1;; i++) {
            if (atomic_load_explicit(&c->n, memory_order_acquire) >= c->target)
                return;
            cpu_relax();
            if ((i & 31) == 0) {
                clock_gettime(CLOCK_MONOTONIC, &t1);
                long ns = (t1.tv_sec - t0.tv_sec) * 1000000000L + (t1.tv_nsec - t0.tv_nsec);
                if (ns > c->spin)
                    break;
            }
        }
    }
    atomic_store_explicit(&c->sleeping, 1, memory_order_seq_cst);
    for (;;) {
        uint32_t v = atomic_load_explicit(&c->n, memory_order_seq_cst);
        if (v >= c->target)
            break;
        futex_wait(&c->n, v);
    }
    atomic_store_explicit(&c->sleeping, 0, memory_order_relaxed);
}

void eng_count_reset(eng_count *c) { atomic_store_explicit(&c->n, 0, memory_order_relaxed); }
