"""Exact distance potentials (our extension of the paper's wavefront, 6.2.2.1).

The paper's wavefront (:class:`potplan.globalmap.potentials.Wavefront`) counts moves; the
potential here is the length of the shortest allowed path to the goal (same moves, no
corner cutting), computed by Dijkstra's algorithm with a bucket queue in integer units of
``1/scale`` cell, resumable, and stopped as soon as a query's start is settled.  A* on
these potentials (:meth:`potplan.globalmap.astar.AStarSearch.search` with ``costs``) expands
essentially only the path's cells.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..potentials import NO_RADIUS, OBSTACLE, OUTSIDE, UNREACHED, move_allowed

#: the largest distance a :class:`DistanceWave` stores (below the sentinels)
DISTANCE_LIMIT = 2**31 - 64

SETTLED, RUNNING, EXHAUSTED, GROW, OVERFLOW = 0, 1, 2, 3, 4


@numba.njit(cache=True)
def _targets_settled(pot, targets, radius):
    """Every target is an obstacle, outside, or has a final potential below ``radius``."""
    if targets.shape[0] == 0:
        return False  # no targets: run the wave to completion
    for t in targets:
        v = pot[t]
        if v == OBSTACLE or v == OUTSIDE:
            continue
        if v >= radius:
            return False
    return True


@numba.njit(cache=True)
def _next_bucket(pot, sizes, k, shift, targets):
    """Bucket ``k`` is done: EXHAUSTED when every bucket is empty (the wave is complete),
    else bucket ``k + 1`` begins: SETTLED if every target is now final, else RUNNING."""
    for j in range(sizes.shape[0]):
        if sizes[j] > 0:
            k += 1
            if _targets_settled(pot, targets, (k + 1) << shift):
                return SETTLED, k
            return RUNNING, k
    return EXHAUSTED, k


@numba.njit(cache=True)
def distance_kernel(pot, ring_c, ring_d, sizes, k, shift, costs, offsets, tstart, tcells,
                    targets, budget):
    """Dijkstra over the flat potential array with a ring of buckets; returns
    (status, k, settled cells).

    Bucket ``k`` holds cells of tentative distance in ``[k*width, (k+1)*width)`` (ring
    slot ``k % B``, ``B`` a power of two), ``width = 2**shift`` being the smallest step
    cost (a unit move; shifts and masks, as divisions would dominate the loop): a
    cell's predecessor on a shortest path lies at least one bucket lower, so when
    bucket ``k`` is reached every cell in it is final and the order inside a bucket
    does not matter (Dial's queue with buckets as wide as the shortest edge; Dinitz
    1978).  Every distance below
    ``(k+1)*width`` is then final, and every cell not yet final is at least that far
    (the radius A* may use for it).  An entry is (cell, distance); one whose distance is
    no longer the cell's is stale and skipped, so each cell is expanded once.

    Stops with SETTLED as soon as every target is final, RUNNING after ``budget``
    expansions, EXHAUSTED when the wave is complete, GROW when a bucket needs more room
    (enlarge and call again), OVERFLOW when a distance would pass DISTANCE_LIMIT.
    """
    nb, cap = ring_c.shape
    mask = nb - 1
    ndirs = offsets.shape[0]
    done = 0
    if _targets_settled(pot, targets, (k + 1) << shift):
        return SETTLED, k, done
    while True:
        b = k & mask
        if sizes[b] == 0:
            status, k = _next_bucket(pot, sizes, k, shift, targets)
            if status != RUNNING:
                return status, k, done
            continue
        if done >= budget:
            return RUNNING, k, done
        for j in range(nb):
            if sizes[j] + ndirs > cap:
                return GROW, k, done
        sizes[b] -= 1
        c = ring_c[b, sizes[b]]
        dc = np.int64(ring_d[b, sizes[b]])
        if pot[c] != dc:
            continue  # stale: the cell was reached by a shorter path since
        done += 1
        for d in range(ndirs):
            n = c + offsets[d]
            pn = pot[n]
            if pn == OBSTACLE or pn == OUTSIDE:
                continue
            nd = dc + costs[d]
            if nd > DISTANCE_LIMIT:  # before the comparison: UNREACHED is below it
                return OVERFLOW, k, done
            if nd >= pn:
                continue
            if not move_allowed(pot, c, d, tstart, tcells):
                continue
            pot[n] = nd
            j = (nd >> shift) & mask
            ring_c[j, sizes[j]] = n
            ring_d[j, sizes[j]] = nd
            sizes[j] += 1


@numba.njit(cache=True)
def octile_kernel(pot, ring_c, ring_d, sizes, k, shift, straight, diagonal, row, targets,
                  budget):
    """:func:`distance_kernel` for the 2D 8-neighbourhood, unrolled: a diagonal move
    needs both orthogonal cells free (the same rule as the touched-cell lists); ``row``
    is the flat offset of one step along x (the padded array's row length).  About 20%
    faster than the general kernel on a 1024^2 grid."""
    nb, cap = ring_c.shape
    mask = nb - 1
    done = 0
    if _targets_settled(pot, targets, (k + 1) << shift):
        return SETTLED, k, done
    ortho = np.empty(4, dtype=np.int64)
    ortho[0], ortho[1], ortho[2], ortho[3] = row, 1, -row, -1
    while True:
        b = k & mask
        if sizes[b] == 0:
            status, k = _next_bucket(pot, sizes, k, shift, targets)
            if status != RUNNING:
                return status, k, done
            continue
        if done >= budget:
            return RUNNING, k, done
        sizes[b] -= 1
        c = ring_c[b, sizes[b]]
        dc = np.int64(ring_d[b, sizes[b]])
        if pot[c] != dc:
            continue
        done += 1
        free0 = free1 = free2 = free3 = False
        for q in range(4):
            n = c + ortho[q]
            pn = pot[n]
            free = pn != OBSTACLE and pn != OUTSIDE
            if q == 0:
                free0 = free
            elif q == 1:
                free1 = free
            elif q == 2:
                free2 = free
            else:
                free3 = free
            nd = dc + straight
            if nd > DISTANCE_LIMIT:  # before the comparison: UNREACHED is below it
                return OVERFLOW, k, done
            if free and nd < pn:
                j = (nd >> shift) & mask
                if sizes[j] >= cap:
                    sizes[b] += 1  # put the cell back: it is expanded again after GROW
                    return GROW, k, done - 1
                pot[n] = nd
                ring_c[j, sizes[j]] = n
                ring_d[j, sizes[j]] = nd
                sizes[j] += 1
        for q in range(4):
            a, e = (free0, free1) if q == 0 else (free1, free2) if q == 1 else \
                (free2, free3) if q == 2 else (free3, free0)
            if not (a and e):
                continue
            n = c + ortho[q] + ortho[(q + 1) % 4]
            pn = pot[n]
            nd = dc + diagonal
            if nd > DISTANCE_LIMIT:
                return OVERFLOW, k, done
            if pn == OBSTACLE or pn == OUTSIDE or nd >= pn:
                continue
            j = (nd >> shift) & mask
            if sizes[j] >= cap:
                sizes[b] += 1
                return GROW, k, done - 1
            pot[n] = nd
            ring_c[j, sizes[j]] = n
            ring_d[j, sizes[j]] = nd
            sizes[j] += 1


def distance_scale(lengths, shape) -> int:
    """Potential units per cell of a :class:`DistanceWave`: the largest power of two
    (at most 2**20) for which a path four times the grid's perimeter in its longest
    moves still fits below DISTANCE_LIMIT (a longer one makes the wave start again at a
    sixteenth of the scale)."""
    longest = float(np.max(lengths)) * 4 * float(sum(shape))
    return int(2 ** max(0, min(20, math.floor(math.log2(DISTANCE_LIMIT / longest)))))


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

    def __init__(self, pot: np.ndarray, goal, offsets, tstart, tcells, lengths, shape):
        self.pot = pot
        self.offsets, self.tstart, self.tcells = offsets, tstart, tcells
        self.lengths = np.asarray(lengths, dtype=np.float64)
        self.goals = np.unique(np.atleast_1d(np.asarray(goal, dtype=np.int64)))
        self.scale = distance_scale(self.lengths, shape)
        row = int(shape[-1])
        eight = {row, 1, -row, -1, row + 1, row - 1, 1 - row, -row - 1}
        self.row = row if len(shape) == 2 and set(np.asarray(offsets).tolist()) == eight \
            and len(offsets) == 8 else 0  # the unrolled 2D 8-neighbour kernel
        self.restarts = 0
        self.expanded = 0  # cells expanded, over restarts too (a restart redoes them)
        self._start_over()

    def _start_over(self) -> None:
        if self.restarts:  # back to the untouched grid: keep OBSTACLE and OUTSIDE
            self.pot[(self.pot >= 0) & (self.pot != OUTSIDE)] = UNREACHED
        self.costs = np.floor(self.lengths * self.scale).astype(np.int64)
        self.width = int(self.costs.min())
        if self.width != self.scale:
            raise ValueError("the neighbour set needs a unit move (the bucket width)")
        self.shift = self.scale.bit_length() - 1
        span = int((self.width - 1 + self.costs.max()) // self.width) + 1
        slots = 1 << (span - 1).bit_length()  # a power of two
        cap = max(1024, 2 * len(self.goals))
        self.ring_c = np.empty((slots, cap), dtype=np.int64)
        self.ring_d = np.empty((slots, cap), dtype=np.int64)
        self.sizes = np.zeros(slots, dtype=np.int64)
        self.pot[self.goals] = 0
        self.ring_c[0, :len(self.goals)] = self.goals
        self.ring_d[0, :len(self.goals)] = 0
        self.sizes[0] = len(self.goals)
        self.k = 0
        self.done = False

    @property
    def radius(self) -> int:
        """Every potential below this is final; cells not final are at least this far."""
        return NO_RADIUS if self.done else (self.k + 1) * self.width

    def run(self, targets=(), should_stop=None, budget: int = 1 << 18) -> bool:
        """Wave until every cell of ``targets`` is final (all cells when empty); False
        if ``should_stop()`` became true first."""
        targets = np.asarray(targets, dtype=np.int64)
        while not self.done:
            if self.row:
                status, self.k, n = octile_kernel(
                    self.pot, self.ring_c, self.ring_d, self.sizes, self.k, self.shift,
                    self.width, int(self.costs.max()), self.row, targets, budget)
            else:
                status, self.k, n = distance_kernel(
                    self.pot, self.ring_c, self.ring_d, self.sizes, self.k, self.shift,
                    self.costs, self.offsets, self.tstart, self.tcells, targets, budget)
            self.expanded += n
            if status == SETTLED:
                return True
            if status == EXHAUSTED:
                self.done = True
                self.ring_c = self.ring_d = None  # release the frontier
            elif status == GROW:
                self._grow()
            elif status == OVERFLOW:
                self.scale = max(1, self.scale // 16)
                self.restarts += 1
                self._start_over()
            elif should_stop is not None and should_stop():
                return False
        return True

    def _grow(self) -> None:
        cap = 2 * self.ring_c.shape[1]
        for name in ("ring_c", "ring_d"):
            old = getattr(self, name)
            new = np.empty((old.shape[0], cap), dtype=np.int64)
            new[:, :old.shape[1]] = old
            setattr(self, name, new)
