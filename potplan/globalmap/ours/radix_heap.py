"""A radix heap: the open list of the wave ordered toward the start (our extension of
the paper's wavefront, 6.2.2.1; :mod:`potplan.globalmap.ours.toward`).

A monotone priority queue (Ahuja, Mehlhorn, Orlin and Tarjan 1990): every key pushed is
at least the last key popped, as A*'s keys are under a consistent bound.  Bucket ``i``
holds the keys whose highest bit differing from the last popped key is bit ``i - 1``
(bucket 0: the keys equal to it); a pop from an empty bucket 0 finds the least key of the
lowest non-empty bucket, makes it the last key and moves that bucket's entries into
lower buckets.  An entry moves down at most once per bit, so a push and a pop cost
O(1) amortised plus O(log C) for C the key range, where a binary heap's cost
O(log n) per operation.  Bucket 0 is a stack: among equal keys the entry pushed last
comes first, which in A* goes deeper along moves that keep ``f``.

The entries live in a pool (``keys``, ``cells``, ``aux`` (a payload the caller packs:
the wave keeps the cell's coordinates there), ``nxt``: each bucket a linked list of pool
slots, ``heads[i]`` its first slot or -1; freed slots are linked in a free list),
and ``meta`` is ``[last, used, free, count, mask]``: the last key popped, the pool's
high-water mark, the free list's first slot, the entries held, and a bitmask of the
non-empty buckets.  The pool never holds more than ``count`` live slots, so a caller
that keeps ``count + k <= capacity`` can push ``k`` entries (:func:`room`).
"""

from __future__ import annotations

import numba
import numpy as np

BUCKETS = 64
LAST, USED, FREE, COUNT, MASK = 0, 1, 2, 3, 4


def new_heap(capacity: int):
    """An empty heap of ``capacity`` pool slots: (keys, cells, aux, nxt, heads, meta)."""
    heads = np.full(BUCKETS, -1, dtype=np.int64)
    meta = np.array([0, 0, -1, 0, 0], dtype=np.int64)
    keys, cells, aux, nxt = np.empty((4, capacity), dtype=np.int64)  # one allocation
    return keys, cells, aux, nxt, heads, meta


def grown(heap):
    """The heap with twice the pool (slots keep their indices)."""
    *pool, heads, meta = heap
    used = int(meta[USED])
    out = new_heap(2 * pool[0].size)
    for new, old in zip(out[:4], pool):
        new[:used] = old[:used]
    return out[:4] + (heads, meta)


@numba.njit(cache=True, inline="always")
def bit_length(x):
    """The number of bits of ``x >= 0`` (0 for 0), by halving."""
    n = 0
    if x >= np.int64(1) << 32:
        x >>= 32
        n += 32
    if x >= 1 << 16:
        x >>= 16
        n += 16
    if x >= 1 << 8:
        x >>= 8
        n += 8
    if x >= 1 << 4:
        x >>= 4
        n += 4
    if x >= 1 << 2:
        x >>= 2
        n += 2
    if x >= 1 << 1:
        x >>= 1
        n += 1
    return n + x


@numba.njit(cache=True, inline="always")
def _link(keys, nxt, heads, meta, s):
    b = bit_length(keys[s] ^ meta[LAST])
    nxt[s] = heads[b]
    heads[b] = s
    meta[MASK] |= np.int64(1) << b


@numba.njit(cache=True, _nrt=False)
def push(keys, cells, aux, nxt, heads, meta, key, cell, payload):
    """Add an entry; ``key`` must be at least the last key popped."""
    s = meta[FREE]
    if s >= 0:
        meta[FREE] = nxt[s]
    else:
        s = meta[USED]
        meta[USED] += 1
    keys[s] = key
    cells[s] = cell
    aux[s] = payload
    _link(keys, nxt, heads, meta, s)
    meta[COUNT] += 1


@numba.njit(cache=True, _nrt=False)
def pop(keys, cells, aux, nxt, heads, meta):
    """The entry of least key (among equal keys the last pushed): (key, cell, payload);
    the heap must not be empty."""
    if heads[0] < 0:
        low = meta[MASK] & -meta[MASK]  # the lowest non-empty bucket
        i = bit_length(low) - 1
        s, prev = heads[i], np.int64(-1)
        least = keys[s]
        while s >= 0:  # the least key, and the list reversed (oldest first)
            least = min(least, keys[s])
            t = nxt[s]
            nxt[s] = prev
            prev, s = s, t
        meta[LAST] = least
        heads[i] = -1
        meta[MASK] &= ~low
        s = prev
        while s >= 0:  # every entry lands in a lower bucket, the newest on top
            t = nxt[s]
            _link(keys, nxt, heads, meta, s)
            s = t
    s = heads[0]
    heads[0] = nxt[s]
    if heads[0] < 0:
        meta[MASK] &= ~np.int64(1)
    nxt[s] = meta[FREE]
    meta[FREE] = s
    meta[COUNT] -= 1
    return keys[s], cells[s], aux[s]


@numba.njit(cache=True, inline="always")
def room(keys, meta, k):
    """Whether ``k`` more entries fit the pool."""
    return meta[COUNT] + k <= keys.shape[0]


@numba.njit(cache=True)
def entries(keys, cells, aux, nxt, heads, meta):
    """Every entry, as (keys, cells, aux) arrays, and the heap emptied (its pool kept)."""
    n = meta[COUNT]
    ok, oc, oa = (np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64),
                  np.empty(n, dtype=np.int64))
    m = 0
    for b in range(BUCKETS):
        s = heads[b]
        while s >= 0:
            ok[m], oc[m], oa[m] = keys[s], cells[s], aux[s]
            m += 1
            s = nxt[s]
        heads[b] = -1
    meta[USED], meta[FREE], meta[COUNT], meta[MASK] = 0, -1, 0, 0
    return ok[:m], oc[:m], oa[:m]
