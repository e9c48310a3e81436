/* SPDX-License-Identifier: MIT
 * The lock-free hand-offs: a single-producer single-consumer command queue
 * (UI or tape in, dynamics thread out) and a triple buffer of snapshots
 * (dynamics thread in, render thread out). */
#include "eng.h"

#include <stdatomic.h>
#include <string.h>

void eng_queue_init(eng_queue *q)
{
    memset(q->slots, 0, sizeof q->slots);
    atomic_init(&q->head, 0);
    atomic_init(&q->tail, 0);
}

bool eng_queue_push(eng_queue *q, const eng_cmd *c)
{
    uint32_t tail = atomic_load_explicit(&q->tail, memory_order_relaxed);
    uint32_t head = atomic_load_explicit(&q->head, memory_order_acquire);
    if (tail - head >= ENG_QUEUE_CAPACITY)
        return false;
    q->slots[tail & (ENG_QUEUE_CAPACITY - 1)] = *c;
    atomic_store_explicit(&q->tail, tail + 1, memory_order_release);
    return true;
}

bool eng_queue_peek(eng_queue *q, eng_cmd *out)
{
    uint32_t head = atomic_load_explicit(&q->head, memory_order_relaxed);
    uint32_t tail = atomic_load_explicit(&q->tail, memory_order_acquire);
    if (head == tail)
        return false;
    *out = q->slots[head & (ENG_QUEUE_CAPACITY - 1)];
    return true;
}

void eng_queue_pop(eng_queue *q)
{
    uint32_t head = atomic_load_explicit(&q->head, memory_order_relaxed);
    atomic_store_explicit(&q->head, head + 1, memory_order_release);
}

/* Triple buffer: `middle` holds the index of the shared slot and a FRESH bit
 * saying the writer put something new there. The writer fills `back`, then
 * swaps it with the middle (setting FRESH); the reader, when FRESH is set,
 * swaps its `front` with the middle (clearing FRESH). Each side owns one
 * slot at every moment, so nothing is ever read while being written. */
#define FRESH 4u

void eng_triple_init(eng_triple *tb)
{
    memset(tb->slot, 0, sizeof tb->slot);
    tb->back = 0;
    atomic_init(&tb->middle, 1);
    tb->front = 2;
    tb->reader_has = false;
}

eng_snapshot *eng_triple_write_slot(eng_triple *tb) { return &tb->slot[tb->back]; }

void eng_triple_publish(eng_triple *tb)
{
    unsigned old = atomic_exchange_explicit(&tb->middle, tb->back | FRESH, memory_order_acq_rel);
    tb->back = old & 3u;
}

const eng_snapshot *eng_triple_read(eng_triple *tb, bool *fresh)
{
    bool got = false;
    if (atomic_load_explicit(&tb->middle, memory_order_acquire) & FRESH) {
        unsigned old = atomic_exchange_explicit(&tb->middle, tb->front, memory_order_acq_rel);
        tb->front = old & 3u;
        got = true;
    }
    if (got)
        tb->reader_has = true;
    if (fresh)
        *fresh = got;
    return tb->reader_has ? &tb->slot[tb->front] : NULL;
}
