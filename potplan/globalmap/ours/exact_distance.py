"""Exact distance potentials (our extension of the paper's wavefront, 6.2.2.1).

The paper's wavefront (:class:`potplan.globalmap.potentials.Wavefront`) counts moves; the
potential here is the length of the shortest allowed path to the goal (same moves, no
corner cutting), computed by Dijkstra's algorithm over a ring of buckets one unit move
wide (no priority queue: :func:`bucket_kernel`) in integer units of ``1/scale`` cell,
resumable, and stopped as soon as a query's start is settled.  A* on these potentials
(:meth:`potplan.globalmap.astar.AStarSearch.search` with ``costs``) expands essentially
only the path's cells.
"""

from __future__ import annotations

import numba
import numpy as np

from ..potentials import NO_RADIUS, OUTSIDE, UNREACHED, move_allowed
from .bucket_ring import (
    CELL_BITS,
    CELL_MASK,
    EXHAUSTED,
    GROW,
    OVERFLOW,
    RUNNING,
    SETTLED,
    bucket_start,
    free_value,
    move_costs,
    targets_settled,
)
from .wave26 import kernel26
from .wave_geometry import (  # noqa: F401 (re-exported: their home before)
    Kernel,
    distance_scale,
    neighbour_masks,
    unrolled_kind,
    wave_geometry,
)


@numba.njit(cache=True, inline="always")
def _push(pot, buckets, tails, ring, sh, n, nd):
    pot[n] = nd
    q = (nd >> sh) & ring
    buckets[q, tails[q]] = (nd << CELL_BITS) | n
    tails[q] += 1


@numba.njit(cache=True, _nrt=False)
def _expand_masked(pot, buckets, tails, ring, sh, c, dc, costs, offsets, need, pn):
    """Relax the neighbours of ``c``: each loaded once, each move one mask test."""
    free = np.int64(0)
    for d in range(offsets.shape[0]):
        v = pot[c + offsets[d]]
        pn[d] = v
        free |= np.int64(free_value(v)) << d
    for d in range(offsets.shape[0]):
        nd = dc + costs[d]
        if (free & need[d]) == need[d] and nd < pn[d]:
            _push(pot, buckets, tails, ring, sh, c + offsets[d], nd)


@numba.njit(cache=True, _nrt=False)
def _expand_listed(pot, buckets, tails, ring, sh, c, dc, costs, offsets, tstart, tcells):
    """Relax the neighbours of ``c``, walking each move's touched-cell list."""
    for d in range(offsets.shape[0]):
        n = c + offsets[d]
        nd = dc + costs[d]
        if free_value(pot[n]) and nd < pot[n] and move_allowed(pot, c, d, tstart, tcells):
            _push(pot, buckets, tails, ring, sh, n, nd)


@numba.njit(cache=True)
def bucket_kernel(pot, buckets, tails, state, sh, costs, offsets, need, tstart, tcells,
                  targets, budget):
    """Dijkstra over the flat potential array with a ring of buckets one unit move wide;
    returns (status, cells settled).

    Every step costs at least the unit move's cost ``1 << sh``, so a cell whose tentative
    distance lies in the lowest non-empty bucket ``[b, b + 1) << sh`` can be improved by
    no other cell (that would take a shorter step): every cell of that bucket is final
    and the bucket is expanded in any order, without a priority queue (Dial's buckets
    of the least edge length: Dinitz 1978; Cherkassky, Goldberg and Radzik 1996).  A
    step of cost ``w`` lands ``w >> sh`` or one more buckets ahead, so the ring holds
    ``buckets.shape[0]`` (a power of two above the largest step) buckets.  An entry
    whose distance is no longer its cell's is stale and skipped, so each cell is
    expanded once.  ``state`` is ``[b, i]``: the lowest bucket and its next entry;
    every potential below ``(b + 1) << sh`` is final.

    ``need[d]`` (when ``need[0] >= 0``) is the bitmask of the neighbours that move ``d``
    needs free (its end cell and every cell its segment touches, all of them among the
    neighbours: the 3D 26-neighbourhood): one load of each neighbour, one mask test a
    move (``_expand_masked``); otherwise the touched-cell lists are walked.

    Stops with SETTLED as soon as every target is final, RUNNING after about ``budget``
    entries, EXHAUSTED when the wave is complete, GROW when a bucket needs more room
    (enlarge and call again), OVERFLOW when a distance could pass DISTANCE_LIMIT.
    """
    ring = buckets.shape[0] - 1  # a power of two, minus one
    moves = offsets.shape[0]
    top = np.int64(costs.max())
    pn = np.empty(moves, dtype=pot.dtype)
    b, i = state[0], state[1]
    done = popped = last = 0
    if targets_settled(pot, targets, (b + 1) << sh):
        return SETTLED, done
    while True:
        cur = b & ring
        if i == 0:
            s, last = bucket_start(pot, tails, b, sh, top, targets, done, last)
            if s != RUNNING:
                state[0], state[1] = b, i
                return s, done
        end = tails[cur]
        while i < end:  # in chunks that cannot overfill a bucket
            room = min((buckets.shape[1] - tails.max()) // moves, budget - popped)
            if room <= 0:
                state[0], state[1] = b, i
                return (RUNNING if popped >= budget else GROW), done
            stop = min(end, i + room)
            popped += stop - i
            for j in range(i, stop):
                c, dc = buckets[cur, j] & CELL_MASK, buckets[cur, j] >> CELL_BITS
                if pot[c] != dc:
                    continue  # stale: the cell was reached by a shorter path since
                done += 1
                if need[0] >= 0:
                    _expand_masked(pot, buckets, tails, ring, sh, c, dc, costs, offsets,
                                   need, pn)
                else:
                    _expand_listed(pot, buckets, tails, ring, sh, c, dc, costs, offsets,
                                   tstart, tcells)
            i = stop
        tails[cur] = 0
        b += 1
        i = 0


@numba.njit(cache=True, _nrt=False)
def octile_kernel(pot, buckets, tails, state, sh, diagonal, row, targets, budget):
    """:func:`bucket_kernel` for the 2D 8-neighbourhood, unrolled: a unit move lands in
    the next bucket, a diagonal one in the next or the one after; a diagonal move needs
    both orthogonal cells free (the same rule as the touched-cell lists); ``row`` is the
    flat offset of one step along x (the padded array's row length; the padding is the
    sentinel border, so no bounds are checked)."""
    cap = buckets.shape[1]
    straight = np.int64(1) << sh
    b, i = state[0], state[1]
    done = popped = last = 0
    if targets_settled(pot, targets, (b + 1) << sh):
        return SETTLED, done
    while True:
        cur, n1, n2 = b & 3, (b + 1) & 3, (b + 2) & 3
        if i == 0:
            s, last = bucket_start(pot, tails, b, sh, diagonal, targets, done, last)
            if s != RUNNING:
                state[0], state[1] = b, i
                return s, done
        end = tails[cur]
        lim = (b + 2) << sh  # a diagonal step to this distance or more lands in n2
        while i < end:  # in chunks that cannot overfill a bucket
            t1, t2 = tails[n1], tails[n2]
            room = min((cap - t1) // 8, (cap - t2) // 4, budget - popped)
            if room <= 0:
                state[0], state[1] = b, i
                return (RUNNING if popped >= budget else GROW), done
            stop = min(end, i + room)
            popped += stop - i
            for j in range(i, stop):
                e = buckets[cur, j]
                c = e & CELL_MASK
                dc = e >> CELL_BITS
                if pot[c] != dc:
                    continue
                done += 1
                ns = dc + straight
                nd = dc + diagonal
                pe, pn, pw, ps = pot[c + row], pot[c + 1], pot[c - row], pot[c - 1]
                fe, fn, fw, fs = free_value(pe), free_value(pn), free_value(pw), free_value(ps)
                hs = ns << CELL_BITS
                if fe and ns < pe:
                    pot[c + row] = ns
                    buckets[n1, t1] = hs | (c + row)
                    t1 += 1
                if fn and ns < pn:
                    pot[c + 1] = ns
                    buckets[n1, t1] = hs | (c + 1)
                    t1 += 1
                if fw and ns < pw:
                    pot[c - row] = ns
                    buckets[n1, t1] = hs | (c - row)
                    t1 += 1
                if fs and ns < ps:
                    pot[c - 1] = ns
                    buckets[n1, t1] = hs | (c - 1)
                    t1 += 1
                hd = nd << CELL_BITS
                far = nd >= lim
                for a, z, off in ((fe, fn, row + 1), (fn, fw, 1 - row), (fw, fs, -row - 1),
                                  (fs, fe, row - 1)):
                    if a and z:
                        m = c + off
                        pm = pot[m]
                        if free_value(pm) and nd < pm:
                            pot[m] = nd
                            if far:
                                buckets[n2, t2] = hd | m
                                t2 += 1
                            else:
                                buckets[n1, t1] = hd | m
                                t1 += 1
            tails[n1], tails[n2] = t1, t2
            i = stop
        tails[cur] = 0
        b += 1
        i = 0


class DistanceWave:
    """The exact shortest-path distance to the goal (our extension of 6.2.2.1), resumable.

    The potential of a cell is the length of the shortest allowed path (same moves and
    no corner cutting as the paper's wavefront) from it to the nearest goal cell, in
    units of ``1/scale`` cell with every step cost rounded down to such a unit
    (``floor(length * scale)``): exact integer arithmetic, never above the true length
    and below it by less than one unit per move (``scale`` is 2**17 on a 1024^2 grid,
    2**20 up to 180 cells a side).  A* searches it in the same units
    (:meth:`potplan.globalmap.astar.AStarSearch.search` with ``costs``): the heuristic is then
    exact, ``f`` is constant along every shortest path, and the tie-break towards deeper
    cells follows one of them, so A* expands essentially only that path's cells.  The
    path is shortest in these units; in true lengths it is within ``m / scale`` cells
    of the shortest (``m`` the number of moves whose length is irrational), i.e. a
    relative error below ``1/scale``.

    ``run(targets)`` stops once every target cell is final (the start's cells of a
    query); a later call resumes the wave.  While it is incomplete, cells still at
    UNREACHED or with a tentative value are at least :attr:`radius` away (in units).

    Parameters are those of :class:`potplan.globalmap.potentials.Wavefront`, plus the move
    lengths in cells.

    Examples
    --------
    >>> from potplan.globalmap.grid import GridSpec, neighbourhood
    >>> from potplan.globalmap.potentials import new_potential_array
    >>> g = GridSpec((0.0, 0.0), 1.0, (3, 3), pad=1)
    >>> nb = neighbourhood(8)
    >>> pot = new_potential_array(g.padded_shape, 1).reshape(-1)
    >>> w = DistanceWave(pot, g.flat((0, 0)), g.offsets_flat(nb), *g.touched_flat(nb),
    ...                  nb.lengths, g.padded_shape)
    >>> w.run()
    True
    >>> [round(float(pot[g.flat(c)]) / w.scale, 4) for c in ((2, 2), (2, 1))]
    [2.8284, 2.4142]
    """

    def __init__(self, pot: np.ndarray, goal, offsets, tstart, tcells, lengths, shape, *,
                 unrolled: bool = True, geometry: tuple | None = None):
        if pot.size > CELL_MASK:
            raise ValueError(f"a grid of {pot.size:,} cells (padded) is beyond the wave's "
                             f"{CELL_MASK:,}")
        self.pot = pot
        self.offsets, self.tstart, self.tcells = offsets, tstart, tcells
        # (``geometry``: the pair's wave_geometry, when the caller has looked it up)
        self.need, self.lengths, self.scale, kind, self.row, self.strides = (
            geometry or wave_geometry(offsets, tstart, tcells, lengths, shape))
        self.goals = (np.array([goal], dtype=np.int64) if isinstance(goal, (int, np.integer))
                      else np.unique(np.atleast_1d(np.asarray(goal, dtype=np.int64))))
        #: the :class:`Kernel` (GENERAL whenever not ``unrolled``)
        self.kernel = kind if unrolled else Kernel.GENERAL
        self.restarts = 0
        self.grown = 0  # times the buckets were enlarged
        self.expanded = 0  # cells expanded, over restarts too (a restart redoes them)
        self._start_over()

    def _start_over(self) -> None:
        self._restart_costs()
        self._new_buckets()

    def _restart_costs(self) -> None:
        """The grid as before any wave (on a restart), the step costs at the scale, the
        goals at 0, not done: what both orders start from."""
        if self.restarts:  # back to the untouched grid: keep OBSTACLE and OUTSIDE
            self.pot[(self.pot >= 0) & (self.pot != OUTSIDE)] = UNREACHED
        costs, self.shift, self.class_costs = move_costs(tuple(self.lengths.tolist()),
                                                         self.scale)
        self.costs = costs.copy()
        self.pot[self.goals] = 0
        self.done = False

    def _new_buckets(self) -> None:
        """The distance order's open list: the bucket ring with the goals at 0."""
        width = 1 << self.shift
        ring = 1 << (int(self.costs.max()) // width + 1).bit_length()
        cap = 1 << max(10, int(2 * len(self.goals) + 2 * len(self.offsets)).bit_length())
        self.buckets = np.empty((ring, cap), dtype=np.int64)
        self.tails = np.zeros(ring, dtype=np.int64)
        self.buckets[0, :len(self.goals)] = self.goals  # distance 0
        self.tails[0] = len(self.goals)
        self.state = np.zeros(2, dtype=np.int64)  # the lowest bucket, the next entry of it

    @property
    def width(self) -> int:
        """The smallest step cost (potential units of a unit move)."""
        return 1 << self.shift

    @property
    def radius(self) -> int:
        """Every potential below this is final; cells not final are at least this far
        (the end of the lowest bucket)."""
        return NO_RADIUS if self.done else int(self.state[0] + 1) << self.shift

    def run(self, targets=(), should_stop=None, budget: int = 1 << 18) -> bool:
        """Wave until every cell of ``targets`` is final (all cells when empty); False
        if ``should_stop()`` became true first."""
        targets = np.asarray(targets, dtype=np.int64)
        while not self.done:
            status, n = self._kernel(targets, budget)
            self.expanded += n
            if status == SETTLED:
                return True
            if status == EXHAUSTED:
                self.done = True
                self._release()
            elif status == GROW:
                self._grow()
                self.grown += 1
            elif status == OVERFLOW:
                self.scale = max(1, self.scale // 16)
                self.restarts += 1
                self._start_over()
            elif should_stop is not None and should_stop():
                return False
        return True

    def final(self, cell: int) -> bool:
        """The cell has its final, finite potential."""
        return 0 <= int(self.pot[cell]) < min(self.radius, int(UNREACHED))

    def final_cells(self) -> np.ndarray:
        """:meth:`final` of every cell, as a flat boolean array."""
        return (self.pot >= 0) & (self.pot < min(self.radius, int(UNREACHED)))

    def _release(self) -> None:
        self.buckets = None  # the wave is complete: release the frontier

    def _kernel(self, targets, budget):
        if self.kernel is Kernel.OCTILE:
            return octile_kernel(self.pot, self.buckets, self.tails, self.state, self.shift,
                                 self.class_costs[1], self.row, targets, budget)
        if self.kernel is Kernel.MOVES26:
            return kernel26(self.pot, self.buckets, self.tails, self.state, self.shift,
                            *self.class_costs, *self.strides, targets, budget)
        return bucket_kernel(self.pot, self.buckets, self.tails, self.state, self.shift,
                             self.costs, self.offsets, self.need, self.tstart, self.tcells,
                             targets, budget)

    def _grow(self) -> None:
        """Twice the capacity, every bucket's entries kept."""
        old = self.buckets
        self.buckets = np.empty((old.shape[0], 2 * old.shape[1]), dtype=np.int64)
        for q in range(old.shape[0]):
            self.buckets[q, :self.tails[q]] = old[q, :self.tails[q]]
