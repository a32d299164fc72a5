"""The 2D wave ordered toward the start over a ring of narrow buckets (our extension of
the paper's wavefront, 6.2.2.1; not in Gupta & Jaiswal 2013).

:class:`potplan.globalmap.ours.toward.TowardWave` settles cells by ``f`` = distance +
a consistent bound of the distance to the start.  Its radix heap costs ~150 ns a cell
(``benchmarks/perf/potplan_grid.py``).  On the 2D 8-neighbourhood this kernel keeps the
open list in a ring of buckets a quarter of a unit move wide instead (Dial's buckets, as
the distance-ordered wave's, but keyed by ``f``).  A bucket is narrower than a move's
reduced cost can be (zero along a straight free path toward the start), so its cells are
not final when it becomes the lowest: it is emptied as a stack (the last pushed first:
deeper along moves that keep ``f``, as the heap's ties), and a cell improved after its
expansion is pushed again and expanded again (label correcting within the bucket; on the
1024^2 random map 258,103 expansions for 258,079 cells closed).  What makes the result
exact is the textbook argument for any order of expansion: every cell whose potential
is not final has a predecessor on its shortest path in the open list, whose key is at
most the cell's ``f``; so once every open key is at least ``F``, every cell with
potential + bound <= ``F`` is final.  ``F`` is the start of the lowest non-empty bucket,
stored where the heap kernel stores the last key closed, so ``TowardWave.final``,
the field and the search (``AStarSearch.search`` with ``toward``) read it unchanged.
Cells on the shortest paths between goal and start share one ``f`` in free space (the
bound is exact there), so they all fall in one bucket; a single target is therefore
also tested when it is expanded: it is final once no live entry of its bucket has a
smaller key (``_target_closed``; the other buckets and the heap hold larger ones), and ``F``
becomes its key, without emptying the bucket.

A step raises ``f`` by at most twice the diagonal's cost (the move, and the bound's
change), so every key pushed lies within the ring's window of buckets.  After a re-key
(a new start) the keys of the open list spread wider; those past the window, or past a
full bucket, wait in the radix heap (:mod:`potplan.globalmap.ours.radix_heap`) and are
moved into the ring when their bucket becomes the lowest (``_spill``).

An entry is one int64: the distance and the cell's offset from the target in 16 bits
each (the cell is the target's flat index plus the offset; the bound needs the offset,
not the cell), so grids with a padded side of ``SIDE_LIMIT`` (2**15) cells or more take
the heap kernel.
"""

from __future__ import annotations

import numba
import numpy as np

from ..potentials import (
    NO_RADIUS,
    OBSTACLE,
    OCTILE_BOUND,
    OUTSIDE,
    UNREACHED,
    target_offset,
    toward_bound,
)
from .bucket_ring import (
    DISTANCE_LIMIT,
    EXHAUSTED,
    GROW,
    OVERFLOW,
    RUNNING,
    SETTLED,
    free_value,
)
from .radix_heap import COUNT, LAST, entries, pop, push

# -- what both kernels of the ordered wave share: the target test and the packed offsets

@numba.njit(cache=True, _nrt=False)
def targets_final(pot, targets, toward, strides, pshape, f):
    """Every target is an obstacle, outside, or final: potential + bound <= ``f`` (the
    least key of the open list, or a lower bound of it).  No targets: False."""
    if targets.shape[0] == 0:
        return False
    for t in targets:
        v = pot[t]
        if v == OBSTACLE or v == OUTSIDE:
            continue
        if v == UNREACHED or np.int64(v) + toward_bound(t, toward, strides, pshape) > f:
            return False
    return True


_BIAS = 1 << 20  # coordinate offsets are packed 21 bits each, biased to be >= 0
_FIELD = (1 << 21) - 1


@numba.njit(cache=True, inline="always")
def _pack(a, b, e):
    return (a + _BIAS) | ((b + _BIAS) << 21) | ((e + _BIAS) << 42)


@numba.njit(cache=True, inline="always")
def _unpack(p):
    return (p & _FIELD) - _BIAS, ((p >> 21) & _FIELD) - _BIAS, ((p >> 42) & _FIELD) - _BIAS


@numba.njit(cache=True, _nrt=False)
def offset_of(c, toward, strides, pshape):
    """Flat cell ``c``'s offset from the target of ``toward``, packed."""
    a, b, e = target_offset(c, toward, strides, pshape)
    return _pack(a, b, e)


#: state of the ring kernel: [F, lowest bucket, least key in the heap]
F, BUCKET, HEAP_MIN = 0, 1, 2
#: buckets per unit move (a power of two)
SUBDIVISION = 4


def ring_width_shift(shift: int) -> int:
    """log2 of a bucket's width: a quarter of the unit move's cost (``1 << shift``)."""
    return max(0, shift - (SUBDIVISION.bit_length() - 1))


def ring_size(diagonal: int, wsh: int) -> int:
    """Buckets in the ring: a power of two above the widest rise of ``f`` in one step
    (twice the diagonal's cost) plus the bucket it starts in."""
    return 1 << ((2 * diagonal >> wsh) + 2).bit_length()


#: a ring entry's offsets from the target are 16 bits each, biased to be >= 0: the ring
#: serves grids of padded sides below this
SIDE_LIMIT = 1 << 15


def ring_capacity(cells: int) -> int:
    """Entries per bucket of a new ring on a grid of ``cells`` cells: a sixteenth of
    them, as a power of two from 1,024 to 4,096.  One bucket takes the lens of cells of
    one ``f`` between goal and start, an area, so on the 200^2 maps of the scene sets a
    ring of 1,024 grew once or twice (up to three times: the diagonal across an empty
    room), each a copy and a new call; the pages of entries never written are never
    touched."""
    return 1 << min(12, max(10, (max(cells // 16, 1) - 1).bit_length()))


def new_ring(size: int, capacity: int = 1 << 10):
    """An empty ring: (entries, tails); an entry is one int64, ``distance << 32`` and the
    cell's offset ``(a, b)`` from the target in 16 bits each (:func:`entry`)."""
    return np.empty((size, capacity), dtype=np.int64), np.zeros(size, dtype=np.int64)


@numba.njit(cache=True, inline="always")
def entry(dist, a, b):
    """A ring entry: distance ``dist`` of the cell at offset ``(a, b)`` from the target."""
    return (dist << 32) | ((a + SIDE_LIMIT) << 16) | (b + SIDE_LIMIT)


@numba.njit(cache=True, inline="always")
def entry_fields(e):
    """(distance, a, b) of a ring entry; the cell is ``base + a * row + b``, ``base`` the
    target's flat index (:func:`target_base`)."""
    return e >> 32, ((e >> 16) & 0xFFFF) - SIDE_LIMIT, (e & 0xFFFF) - SIDE_LIMIT


@numba.njit(cache=True, inline="always")
def target_base(toward, row):
    """The flat index of the target of ``toward`` (2D; 0 without a target: the offsets
    are then the cell's own coordinates)."""
    return toward[5] * row + toward[6]


def grown_ring(ring):
    """The ring with twice the capacity per bucket, every entry kept.  Only the
    entries are copied: the new arrays' pages past them are not touched (a lens of equal
    ``f`` fills one bucket; the others stay small)."""
    bk, tails = ring
    out = new_ring(bk.shape[0], 2 * bk.shape[1])
    for q, n in enumerate(tails.tolist()):
        out[0][q, :n] = bk[q, :n]
    out[1][:] = tails
    return out


@numba.njit(cache=True, inline="always")
def _octile(a, b, c1, c2, slack):
    """The octile bound of an offset ``(a, b)`` from the target, less ``slack``."""
    a, b = abs(a), abs(b)
    lo, hi = min(a, b), max(a, b)
    return max(lo * c2 + (hi - lo) * c1 - slack, np.int64(0))


@numba.njit(cache=True, inline="always")
def _put(bk, tails, q, dist, a, b):
    uq = np.uint64(q)  # unsigned indices: no test for a negative index
    t = tails[uq]
    bk[uq, np.uint64(t)] = entry(dist, a, b)
    tails[uq] = t + 1
    return t + 1


@numba.njit(cache=True, _nrt=False)
def _peek(keys, cells, aux, nxt, heads, meta):
    """The heap's least key (the entry popped and pushed back); NO_RADIUS if empty."""
    if meta[COUNT] == 0:
        return np.int64(NO_RADIUS)
    k, c, p = pop(keys, cells, aux, nxt, heads, meta)
    push(keys, cells, aux, nxt, heads, meta, k, c, p)
    return k


@numba.njit(cache=True, _nrt=False)
def _spill(pot, bk, tails, q, limit, keys, cells, aux, nxt, heads, meta, state, c1, c2, slack):
    """Move the heap's entries of keys below ``limit`` into bucket ``q`` (stale ones
    dropped), the first past it pushed back as the heap's least; False if the bucket
    filled first (``state``'s least key is then still a lower bound)."""
    while meta[COUNT] > 0:
        if tails[q] >= bk.shape[1]:
            return False
        k, c, p = pop(keys, cells, aux, nxt, heads, meta)
        if k >= limit:
            push(keys, cells, aux, nxt, heads, meta, k, c, p)
            state[HEAP_MIN] = k
            return True
        x, y, _ = _unpack(p)
        dist = k - _octile(x, y, c1, c2, slack)
        if np.int64(pot[c]) == dist:
            _put(bk, tails, q, dist, x, y)
    state[HEAP_MIN] = NO_RADIUS
    return True


@numba.njit(cache=True, _nrt=False)
def _target_closed(pot, bk, tails, q, state, base, row, dist, x, y, c1, c2, slack):
    """Whether the target just expanded (at ``dist``, offset ``(x, y)``) is final: no
    live entry of its bucket ``q`` has a smaller key (the other buckets' and the heap's
    keys are past bucket ``q``'s); if so its key becomes ``state``'s F."""
    f = dist + _octile(x, y, c1, c2, slack)
    for t in range(tails[q]):
        d, a, b = entry_fields(bk[q, t])
        if np.int64(pot[base + a * row + b]) != d:
            continue
        if d + _octile(a, b, c1, c2, slack) < f:
            return False
    state[F] = f
    return True


@numba.njit(cache=True, inline="always")
def _next_bucket(tails, meta, state, b, wsh):
    """The bucket after ``b`` holding an entry, in the ring or the heap (-1: none); it
    becomes the lowest: ``state``'s F is its start."""
    if tails.max() == 0:
        if meta[COUNT] == 0:
            return np.int64(-1)
        b = max(b + 1, state[HEAP_MIN] >> wsh)
    else:
        b += 1
    state[BUCKET], state[F] = b, b << wsh
    return b


@numba.njit(cache=True, inline="always")
def _costs(toward):
    """(unit cost, diagonal cost, slack) of ``toward``'s octile bound; zeros without one
    (:func:`_octile` is then 0)."""
    if toward[0] == OCTILE_BOUND:
        return toward[2], toward[3], toward[1]
    return np.int64(0), np.int64(0), np.int64(0)


@numba.njit(cache=True, _nrt=False)
def _heap_least(meta, state):
    """The heap's least key, NO_RADIUS when it is empty."""
    return state[HEAP_MIN] if meta[COUNT] > 0 else np.int64(NO_RADIUS)


@numba.njit(cache=True)
def ring_kernel(pot, bk, tails, keys, cells, aux, nxt, heads, meta, state, wsh, c1, c2, row,
                toward, strides, pshape, targets, budget):
    """A* from the goal over the 2D 8 moves (written out as ``octile_kernel``: a diagonal
    needs both orthogonal cells free), the open list in the ring (module docstring);
    returns (status, cells expanded).  ``state``: [F, lowest bucket, least key in the
    heap]; buckets ``1 << wsh`` units wide; ``c1``, ``c2`` the unit and diagonal costs;
    ``toward`` the bound (OCTILE_BOUND or none).  Statuses as the other kernels':
    SETTLED once every target is final (tested when a bucket becomes the lowest),
    RUNNING after ``budget`` entries, EXHAUSTED, GROW (a bucket needs room: enlarge and
    call again), OVERFLOW."""
    octile = toward[0] == OCTILE_BOUND
    b1, b2, slack = (toward[2], toward[3], toward[1]) if octile else (0, 0, 0)
    mask = bk.shape[0] - 1
    cap = bk.shape[1]
    base = target_base(toward, row)
    done = popped = 0
    b = state[BUCKET]
    hi = tails.max()
    one = targets[0] if targets.shape[0] == 1 else -1  # a single target: tested when closed
    if targets_final(pot, targets, toward, strides, pshape, state[F]):
        return SETTLED, done
    # the heap's count and least key change only in _spill and _next_bucket: kept in
    # registers, not reloaded after every store to the ring
    spill_below = _heap_least(meta, state)
    while True:
        cur = b & mask
        if spill_below < (b + 1) << wsh:
            if not _spill(pot, bk, tails, cur, (b + 1) << wsh, keys, cells, aux, nxt, heads,
                          meta, state, b1, b2, slack):
                return GROW, done  # the bucket is full
            spill_below = _heap_least(meta, state)
            hi = max(hi, tails[cur])
            continue
        if tails[cur] == 0:  # the lowest bucket is empty: the next one becomes the lowest
            b = _next_bucket(tails, meta, state, b, wsh)
            if b < 0:
                return EXHAUSTED, done
            spill_below = _heap_least(meta, state)
            if targets_final(pot, targets, toward, strides, pshape, state[F]):
                return SETTLED, done
            continue
        if hi + 8 > cap:
            hi = tails.max()
            if hi + 8 > cap:
                return GROW, done
        if popped >= budget:
            return RUNNING, done
        t = tails[cur] - 1
        tails[cur] = t
        dc, x, y = entry_fields(bk[np.uint64(cur), np.uint64(t)])
        c = base + x * row + y
        popped += 1
        if np.int64(pot[np.uint64(c)]) != dc:
            continue  # stale: the cell was reached by a shorter path since
        if dc + c2 > DISTANCE_LIMIT:
            return OVERFLOW, done
        done += 1
        ns, nd = dc + c1, dc + c2
        pe, pn = pot[np.uint64(c + row)], pot[np.uint64(c + 1)]
        pw, ps = pot[np.uint64(c - row)], pot[np.uint64(c - 1)]
        fe, fn, fw, fs = free_value(pe), free_value(pn), free_value(pw), free_value(ps)
        for ok, pv, off, dx, dy in ((fe, pe, row, 1, 0), (fn, pn, 1, 0, 1),
                                    (fw, pw, -row, -1, 0), (fs, ps, -1, 0, -1)):
            if ok and ns < pv:
                pot[np.uint64(c + off)] = ns
                q = ((ns + _octile(x + dx, y + dy, b1, b2, slack)) >> wsh) & mask
                hi = max(hi, _put(bk, tails, q, ns, x + dx, y + dy))
        for u, v, off, dx, dy in ((fe, fn, row + 1, 1, 1), (fn, fw, 1 - row, -1, 1),
                                  (fw, fs, -row - 1, -1, -1), (fs, fe, row - 1, 1, -1)):
            if u and v:
                m = np.uint64(c + off)
                pm = pot[m]
                if free_value(pm) and nd < pm:
                    pot[m] = nd
                    q = ((nd + _octile(x + dx, y + dy, b1, b2, slack)) >> wsh) & mask
                    hi = max(hi, _put(bk, tails, q, nd, x + dx, y + dy))
        if c == one and _target_closed(pot, bk, tails, cur, state, base, row, dc, x, y, b1, b2,
                                       slack):
            return SETTLED, done


@numba.njit(cache=True)
def ring_rekey(pot, bk, tails, keys, cells, aux, nxt, heads, meta, state, wsh, old, new,
               strides, pshape):
    """The open list (ring and heap) keyed by the bound ``new`` instead of ``old``, stale
    entries dropped: keys within the ring's window from the least go to the ring, the
    others (and any past a full bucket) to the heap, which must have room for every
    entry.  Sets ``state`` (F = the least key); returns the least key (-1: empty).  An
    entry's offset from the new target is its offset from the old one plus the shift
    between the targets, so no key needs the cell's coordinates (no division)."""
    hk, hc, hp = entries(keys, cells, aux, nxt, heads, meta)
    n = hk.shape[0] + tails.sum()
    dist, cell = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    xs, ys = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    o1, o2, oslack = _costs(old)
    dx, dy = old[5] - new[5], old[6] - new[6]
    m = 0
    for i in range(hk.shape[0]):
        a, b, _ = _unpack(hp[i])
        dist[m], cell[m] = hk[i] - _octile(a, b, o1, o2, oslack), hc[i]
        xs[m], ys[m] = a + dx, b + dy
        m += 1
    base, row = target_base(old, strides[0]), strides[0]
    for q in range(bk.shape[0]):
        for t in range(tails[q]):
            d, a, b = entry_fields(bk[q, t])
            dist[m], cell[m] = d, base + a * row + b
            xs[m], ys[m] = a + dx, b + dy
            m += 1
        tails[q] = 0
    n1, n2, nslack = _costs(new)
    key = np.full(m, -1, dtype=np.int64)  # -1: stale
    least = np.int64(-1)
    for i in range(m):
        if np.int64(pot[cell[i]]) == dist[i]:
            key[i] = dist[i] + _octile(xs[i], ys[i], n1, n2, nslack)
            least = key[i] if least < 0 else min(least, key[i])
    if least < 0:
        state[HEAP_MIN] = NO_RADIUS
        return least
    b = least >> wsh
    meta[LAST] = least
    for i in range(m):
        k = key[i]
        if k < 0:
            continue
        q = (k >> wsh) & (bk.shape[0] - 1)
        if (k >> wsh) < b + bk.shape[0] and tails[q] < bk.shape[1]:
            _put(bk, tails, q, dist[i], xs[i], ys[i])
        else:
            push(keys, cells, aux, nxt, heads, meta, k, cell[i], _pack(xs[i], ys[i], 0))
    state[F], state[BUCKET] = least, b
    state[HEAP_MIN] = _peek(keys, cells, aux, nxt, heads, meta)
    return least
