"""Exact distance potentials (our extension of the paper's wavefront, 6.2.2.1).

The paper's wavefront (:class:`potplan.globalmap.potentials.Wavefront`) counts moves; the
potential here is the length of the shortest allowed path to the goal (same moves, no
corner cutting), computed by Dijkstra's algorithm with one FIFO queue per step cost (no
priority queue: :func:`fifo_kernel`) in integer units of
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
#: an entry of a queue is ``distance << CELL_BITS | cell``: one int64, ordered by distance
CELL_BITS = 32
CELL_MASK = (1 << CELL_BITS) - 1
#: a queue whose tail is this close to its head (modulo its capacity) is grown first
_ROOM = 32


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


@numba.njit(cache=True, inline="always")
def _free(v):
    """Neither OBSTACLE (-1) nor OUTSIDE: one unsigned comparison."""
    return np.uint32(v) < np.uint32(OUTSIDE)


@numba.njit(cache=True)
def _pop_least(queues, head, tail):
    """Index of the queue whose head entry is least, -1 when every queue is empty."""
    best, which = np.int64(-1), -1
    mask = queues.shape[1] - 1
    for q in range(queues.shape[0]):
        if head[q] < tail[q]:
            e = queues[q, head[q] & mask]
            if which < 0 or e < best:
                best, which = e, q
    return which


@numba.njit(cache=True)
def _no_room(head, tail, cap):
    for q in range(head.shape[0]):
        if tail[q] - head[q] > cap - _ROOM:
            return True
    return False


@numba.njit(cache=True)
def _is_target(c, targets):
    for t in targets:
        if t == c:
            return True
    return False


@numba.njit(cache=True)
def fifo_kernel(pot, queues, head, tail, k, cls, costs, offsets, tstart, tcells, targets,
                budget):
    """Dijkstra over the flat potential array with one FIFO queue per step cost; returns
    (status, k, cells settled).

    Every move of class ``cls[d]`` costs ``costs[cls[d]]``.  Cells leave the wave in
    order of distance, so the entries pushed onto one queue (a popped distance plus that
    queue's fixed cost) are in order too: the least tentative distance is at the head of
    one of the queues, and Dijkstra's algorithm needs no priority queue (one FIFO per
    distinct edge cost; the technique of "multiple queues" for few edge lengths, e.g.
    Cherkassky, Goldberg and Radzik 1996).  An entry whose distance is no longer its
    cell's is stale and skipped, so each cell is expanded once.  ``k`` is the last
    distance popped: every potential up to ``k`` is final.

    Stops with SETTLED as soon as every target is final, RUNNING after ``budget``
    expansions, EXHAUSTED when the wave is complete, GROW when a queue needs more room
    (enlarge and call again), OVERFLOW when a distance could pass DISTANCE_LIMIT.
    """
    cap = queues.shape[1]
    mask = cap - 1
    few = targets.shape[0] <= 8
    top = np.int64(costs.max())
    done = 0
    if _targets_settled(pot, targets, k + 1):
        return SETTLED, k, done
    while True:
        q = _pop_least(queues, head, tail)
        if q < 0:
            return EXHAUSTED, k, done
        if done >= budget:
            return RUNNING, k, done
        if _no_room(head, tail, cap):
            return GROW, k, done
        e = queues[q, head[q] & mask]
        head[q] += 1
        c = e & CELL_MASK
        dc = e >> CELL_BITS
        if pot[c] != dc:
            continue  # stale: the cell was reached by a shorter path since
        k = dc
        done += 1
        if dc + top > DISTANCE_LIMIT:
            return OVERFLOW, k, done
        for d in range(offsets.shape[0]):
            n = c + offsets[d]
            j = cls[d]
            nd = dc + costs[j]
            if not (_free(pot[n]) and nd < pot[n] and move_allowed(pot, c, d, tstart, tcells)):
                continue
            pot[n] = nd
            queues[j, tail[j] & mask] = (nd << CELL_BITS) | n
            tail[j] += 1
        if (few and _is_target(c, targets) or not few and (done & 255) == 0) \
                and _targets_settled(pot, targets, k + 1):
            return SETTLED, k, done


@numba.njit(cache=True)
def octile_kernel(pot, queues, head, tail, k, straight, diagonal, row, targets, budget):
    """:func:`fifo_kernel` for the 2D 8-neighbourhood, unrolled: queue 0 takes the unit
    moves, queue 1 the diagonal ones; a diagonal move needs both orthogonal cells free
    (the same rule as the touched-cell lists); ``row`` is the flat offset of one step
    along x (the padded array's row length; the padding is the sentinel border, so no
    bounds are checked)."""
    cap = queues.shape[1]
    mask = cap - 1
    few = targets.shape[0] <= 8
    done = 0
    if _targets_settled(pot, targets, k + 1):
        return SETTLED, k, done
    while True:
        h0, h1 = head[0], head[1]
        e0 = queues[0, h0 & mask] if h0 < tail[0] else -1
        e1 = queues[1, h1 & mask] if h1 < tail[1] else -1
        if e0 < 0 and e1 < 0:
            return EXHAUSTED, k, done
        if done >= budget:
            return RUNNING, k, done
        if tail[0] - h0 > cap - _ROOM or tail[1] - h1 > cap - _ROOM:
            return GROW, k, done
        if e1 < 0 or (e0 >= 0 and e0 <= e1):
            e = e0
            head[0] = h0 + 1
        else:
            e = e1
            head[1] = h1 + 1
        c = e & CELL_MASK
        dc = e >> CELL_BITS
        if pot[c] != dc:
            continue
        k = dc
        done += 1
        if dc + diagonal > DISTANCE_LIMIT:
            return OVERFLOW, k, done
        ns = dc + straight
        nd = dc + diagonal
        pe, pn, pw, ps = pot[c + row], pot[c + 1], pot[c - row], pot[c - 1]
        fe, fn, fw, fs = _free(pe), _free(pn), _free(pw), _free(ps)
        t0 = tail[0]
        if fe and ns < pe:
            pot[c + row] = ns
            queues[0, t0 & mask] = (ns << CELL_BITS) | (c + row)
            t0 += 1
        if fn and ns < pn:
            pot[c + 1] = ns
            queues[0, t0 & mask] = (ns << CELL_BITS) | (c + 1)
            t0 += 1
        if fw and ns < pw:
            pot[c - row] = ns
            queues[0, t0 & mask] = (ns << CELL_BITS) | (c - row)
            t0 += 1
        if fs and ns < ps:
            pot[c - 1] = ns
            queues[0, t0 & mask] = (ns << CELL_BITS) | (c - 1)
            t0 += 1
        tail[0] = t0
        t1 = tail[1]
        for a, b, off in ((fe, fn, row + 1), (fn, fw, 1 - row), (fw, fs, -row - 1),
                          (fs, fe, row - 1)):
            if a and b:
                m = c + off
                pm = pot[m]
                if _free(pm) and nd < pm:
                    pot[m] = nd
                    queues[1, t1 & mask] = (nd << CELL_BITS) | m
                    t1 += 1
        tail[1] = t1
        if (few and _is_target(c, targets) or not few and (done & 255) == 0) \
                and _targets_settled(pot, targets, k + 1):
            return SETTLED, k, done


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
        if pot.size > CELL_MASK:
            raise ValueError(f"a grid of {pot.size:,} cells (padded) is beyond the wave's "
                             f"{CELL_MASK:,}")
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
        if self.costs.min() < 1:
            raise ValueError("every move needs a positive cost")
        # one FIFO queue per distinct step cost, the unrolled kernel's: unit, diagonal
        levels, self.cls = np.unique(self.costs, return_inverse=True)
        self.levels = levels.astype(np.int64)
        self.cls = self.cls.astype(np.int64)
        cap = 1 << max(10, int(2 * len(self.goals) + _ROOM).bit_length())
        self.queues = np.empty((len(self.levels), cap), dtype=np.int64)
        self.head = np.zeros(len(self.levels), dtype=np.int64)
        self.tail = np.zeros(len(self.levels), dtype=np.int64)
        self.pot[self.goals] = 0
        self.queues[0, :len(self.goals)] = self.goals  # distance 0
        self.tail[0] = len(self.goals)
        self.k = -1  # no distance popped yet
        self.done = False

    @property
    def width(self) -> int:
        """The smallest step cost (potential units of a unit move)."""
        return int(self.costs.min())

    @property
    def radius(self) -> int:
        """Every potential below this is final; cells not final are at least this far."""
        return NO_RADIUS if self.done else self.k + 1

    def run(self, targets=(), should_stop=None, budget: int = 1 << 18) -> bool:
        """Wave until every cell of ``targets`` is final (all cells when empty); False
        if ``should_stop()`` became true first."""
        targets = np.asarray(targets, dtype=np.int64)
        while not self.done:
            if self.row:
                status, self.k, n = octile_kernel(
                    self.pot, self.queues, self.head, self.tail, self.k,
                    int(self.levels[0]), int(self.levels[1]), self.row, targets, budget)
            else:
                status, self.k, n = fifo_kernel(
                    self.pot, self.queues, self.head, self.tail, self.k, self.cls,
                    self.levels, self.offsets, self.tstart, self.tcells, targets, budget)
            self.expanded += n
            if status == SETTLED:
                return True
            if status == EXHAUSTED:
                self.done = True
                self.queues = None  # release the frontier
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
        """Twice the capacity, every queue's entries kept in order from index 0."""
        old, cap = self.queues, self.queues.shape[1]
        new = np.empty((old.shape[0], 2 * cap), dtype=np.int64)
        for q in range(old.shape[0]):
            idx = np.arange(self.head[q], self.tail[q]) & (cap - 1)
            new[q, :idx.size] = old[q, idx]
            self.tail[q] -= self.head[q]
            self.head[q] = 0
        self.queues = new
