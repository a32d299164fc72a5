"""A* over the potentials (paper 6.2.2.5).

A* keeps an open list (generated, not yet expanded: a binary heap on ``f = g + h``) and a
closed list (expanded), as the paper describes; ``g`` is the Euclidean length of the
moves so far (1, sqrt(2), sqrt(5), ... cells) and ``h`` comes from the potentials:

    h(n) = max(LP(potential(n), L1(n, goal)), euclidean(n, goal))

The potential counts the fewest moves from ``n`` to the goal, so any path from ``n``
has at least that many moves and covers at least the L1 displacement; ``LP`` is the
least length such a path can have given the lengths and L1 lengths of the move types
(:func:`lp_bound`; with 4 or 6 directions it is the potential itself, with 8 directions
``p + (sqrt(2) - 1) * max(0, m - p)``).  Appending one move to a path from the next cell
gives a feasible path from ``n``, so the bound is consistent, and so is the maximum with
the straight-line distance.  A* with a closed list and a consistent heuristic returns a
shortest path for the neighbour set (ties go to larger ``g``).

The paper also states its motion rule as forces: :mod:`potplan.globalmap.descent`.

The search kernel is compiled and resumable (it stops after a budget of expansions so
the caller can poll a termination condition) and keeps its arrays between queries,
resetting only the cells a query touched.  Its helpers (the heap, the heuristic) are
compiled without numba's reference counting (``_nrt=False``: they neither allocate nor
return arrays).  With it each call counted every array argument up and down with atomic
instructions, which took about two thirds of the search on a 1024^2 grid (``perf``).
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from .grid import CellPath, move_steps
from .potentials import (
    NO_RADIUS,
    NO_TOWARD,
    OUTSIDE,
    UNREACHED,
    bound_of_offset,
    move_allowed,
)

START_DIR = 48  # parent code of the start cell; real directions are 0..47
CLOSED = 64  # added to a parent code when the cell is expanded
UNSEEN = -2

RUNNING, FOUND, EXHAUSTED, GROW = 0, 1, 2, 3


@numba.njit(cache=True, _nrt=False)
def _push(hf, hg, hi, size, f, g, i):
    k = size
    hf[k] = f
    hg[k] = g
    hi[k] = i
    while k > 0:
        p = (k - 1) >> 1
        if hf[p] < hf[k] or (hf[p] == hf[k] and hg[p] >= hg[k]):
            break
        hf[p], hf[k] = hf[k], hf[p]
        hg[p], hg[k] = hg[k], hg[p]
        hi[p], hi[k] = hi[k], hi[p]
        k = p
    return size + 1


@numba.njit(cache=True, _nrt=False)
def _pop(hf, hg, hi, size):
    f, g, i = hf[0], hg[0], hi[0]
    size -= 1
    hf[0], hg[0], hi[0] = hf[size], hg[size], hi[size]
    k = 0
    while True:
        a = 2 * k + 1
        if a >= size:
            break
        b = a + 1
        m = a
        if b < size and (hf[b] < hf[a] or (hf[b] == hf[a] and hg[b] > hg[a])):
            m = b
        if hf[k] < hf[m] or (hf[k] == hf[m] and hg[k] >= hg[m]):
            break
        hf[m], hf[k] = hf[k], hf[m]
        hg[m], hg[k] = hg[k], hg[m]
        hi[m], hi[k] = hi[k], hi[m]
        k = m
    return f, g, i, size


@numba.njit(cache=True, _nrt=False)
def lp_bound(p, m, cost, cover):
    """Least length of ``p`` or more moves covering an L1 displacement ``m``.

    The optimum of: minimise sum(cost_i n_i) subject to sum(n_i) >= p,
    sum(cover_i n_i) >= m, n >= 0, where move type i has length cost_i and L1 length
    cover_i.  A vertex of this LP uses one type, or two types with both constraints
    tight; all are tried.
    """
    best = np.inf
    t = cost.shape[0]
    for i in range(t):
        n = max(p, m / cover[i])
        best = min(best, n * cost[i])
        for j in range(t):
            if cover[j] <= cover[i]:
                continue
            # n_i + n_j = p, cover_i n_i + cover_j n_j = m
            nj = (m - cover[i] * p) / (cover[j] - cover[i])
            ni = p - nj
            if ni >= 0 and nj >= 0:
                best = min(best, ni * cost[i] + nj * cost[j])
    return best


@numba.njit(cache=True, _nrt=False)
def _line_offset(xyz, start_xyz, goal_xyz, dim):
    """Distance of the cell at padded coordinates ``xyz`` from the start-goal line,
    scaled into [0, 1/2) by the factor stored after the start's coordinates
    (``1 / (2 * (sum(pshape) + 1))``)."""
    uu = 0.0
    pu = 0.0
    pp = 0.0
    for k in range(dim):
        u = goal_xyz[k] - start_xyz[k]
        q = xyz[k] - start_xyz[k]
        uu += u * u
        pu += q * u
        pp += q * q
    d2 = pp - (pu * pu / uu if uu > 0 else 0.0)
    return math.sqrt(max(d2, 0.0)) * start_xyz[dim]  # start_xyz[dim]: the scale factor


@numba.njit(cache=True, _nrt=False)
def _exact_part(pot, n, xyz, radius, toward):
    """The integer part of h over distances: (the potential capped by ``radius`` less
    the TowardWave's bound, NO_TOWARD's being 0; whether the potential was under it)."""
    v = np.int64(pot[n])
    cap = radius - bound_of_offset(xyz[0] - toward[5], xyz[1] - toward[6],
                                   xyz[2] - toward[7], toward)
    return float(cap if v > cap else v), v <= cap


@numba.njit(cache=True, _nrt=False)
def _exact_fraction(settled, xyz, goal, goal_xyz, dim, start_xyz, toward):
    """The fraction h adds to :func:`_exact_part` (below 1): among equal ``f``, cells
    near the straight line first (< 1/2 unit) and, with the ordered wave, settled cells
    first (+1/2 for the others)."""
    h = _line_offset(xyz, start_xyz, goal_xyz, dim) if goal >= 0 else 0.0
    if toward[0] != 0 and not settled:
        h += 0.5
    return h


@numba.njit(cache=True, _nrt=False)
def _moves_heuristic(pot, n, xyz, goal, goal_xyz, dim, cost, cover):
    """h of cell ``n`` at padded coordinates ``xyz`` over the paper's wavefront (module
    docstring)."""
    if goal < 0:  # several goal cells (potential 0): the potential's bound alone
        return lp_bound(float(pot[n]), 0.0, cost, cover)
    d2 = 0.0
    manhattan = 0.0
    for k in range(dim):
        d = abs(xyz[k] - goal_xyz[k])
        d2 += d * d
        manhattan += d
    return max(lp_bound(float(pot[n]), manhattan, cost, cover), math.sqrt(d2))


@numba.njit(cache=True)
def astar_kernel(pot, g, parent, seen, nseen, hf, hg, hi, hsize, goal, goal_xyz, strides,
                 pshape, offsets, steps, lengths, tstart, tcells, blocked, use_blocked,
                 mcost, mcover, exact, radius, start_xyz, toward, prune, budget):
    """Expand up to ``budget`` cells.  Returns (status, hsize, nseen, expanded, cell).

    A neighbour whose ``f`` is ``prune`` or more is not pushed (``inf``: every one is;
    only distances are pruned).

    ``goal`` is the goal cell, or -1 for "any cell of potential 0" (several goals);
    ``cell`` is the goal cell reached when status is FOUND.  ``exact``, ``radius`` and
    ``toward``: the kind of potentials, as in :meth:`AStarSearch.search`.
    """
    ndirs = offsets.shape[0]
    dim = strides.shape[0]
    done = 0
    cap = hf.shape[0]
    cxyz = np.zeros(3, dtype=np.int64)  # the expanded cell's padded coordinates
    nxyz = np.zeros(3, dtype=np.int64)  # a neighbour's (steps: no division a neighbour)
    while hsize > 0 and done < budget:
        if hsize + ndirs > cap:
            return GROW, hsize, nseen, done, -1
        f, gc, c, hsize = _pop(hf, hg, hi, hsize)
        if parent[c] >= CLOSED or gc > g[c]:
            continue  # stale open-list entry
        parent[c] += CLOSED
        done += 1
        if c == goal or (goal < 0 and pot[c] == 0):
            return FOUND, hsize, nseen, done, c
        for k in range(dim):
            cxyz[k] = (c // strides[k]) % pshape[k]
        for d in range(ndirs):
            n = c + offsets[d]
            un = np.uint64(n)  # unsigned: numba tests no index for a wrap-around
            pn = pot[un]
            if pn < 0 or pn == OUTSIDE or parent[un] >= CLOSED:
                continue
            if pn == UNREACHED and radius == NO_RADIUS:  # a complete wave never got here
                continue
            if use_blocked and (blocked[c] >> np.uint64(d)) & np.uint64(1):
                continue
            for k in range(3):
                nxyz[k] = cxyz[k] + steps[d, k]
            ng = g[c] + lengths[d]
            h, settled = 0.0, True
            if exact:  # distances: the potential, capped (module docstring; ``search``)
                h, settled = _exact_part(pot, n, nxyz, radius, toward)
                # h's fraction is below 1: f >= prune (an integer) iff its integer part is
                if ng + h >= prune:
                    continue  # no shortest path through n: before the move's checks
            if not move_allowed(pot, c, d, tstart, tcells):
                continue
            if parent[un] == UNSEEN or ng < g[un]:  # g of a cell not seen is not set
                if parent[un] == UNSEEN:
                    if nseen < seen.shape[0]:
                        seen[nseen] = n
                    nseen += 1
                g[un] = ng
                parent[un] = d
                if exact:
                    h += _exact_fraction(settled, nxyz, goal, goal_xyz, dim, start_xyz, toward)
                else:
                    h = _moves_heuristic(pot, n, nxyz, goal, goal_xyz, dim, mcost, mcover)
                hsize = _push(hf, hg, hi, hsize, ng + h, ng, n)
    return (RUNNING if hsize > 0 else EXHAUSTED), hsize, nseen, done, -1


def move_types(vectors, lengths) -> tuple[np.ndarray, np.ndarray]:
    """Distinct (length, L1 length) move types of a neighbour set, for :func:`lp_bound`.

    Without the vectors, every move is taken to cover one cell (a weaker bound).  The
    same for every search of a neighbour set: worked out once (copies handed out).
    """
    if vectors is not None and not isinstance(vectors, tuple):
        vectors = tuple(tuple(int(x) for x in v) for v in vectors)
    mcost, mcover = _move_types(vectors, tuple(float(c) for c in lengths))
    return mcost.copy(), mcover.copy()


@functools.lru_cache(maxsize=64)
def _move_types(vectors: tuple | None, lengths: tuple) -> tuple[np.ndarray, np.ndarray]:
    if vectors is None:
        return np.array([float(np.min(lengths))]), np.array([1.0])
    best: dict[float, float] = {}
    for v, c in zip(vectors, lengths):
        a = float(sum(abs(x) for x in v))
        best[a] = min(best.get(a, np.inf), float(c))
    covers = sorted(best)
    return np.array([best[a] for a in covers]), np.array(covers)


class AStarSearch:
    """Reusable A* over one padded grid (arrays kept between queries).

    Parameters
    ----------
    shape : tuple
        Padded grid shape.
    offsets, lengths, tstart, tcells : ndarray
        The neighbour set (flat offsets, move lengths in cells, CSR of touched cells).

    Attributes
    ----------
    expanded : int
        Cells expanded by the last search.
    """

    def __init__(self, shape, offsets, lengths, tstart, tcells, reverse, offsets_vectors=None):
        n = math.prod(int(s) for s in shape)
        if len(offsets) > START_DIR:
            raise ValueError(f"at most {START_DIR} directions are supported")
        self.shape = tuple(shape)
        self.pshape = np.asarray(shape, dtype=np.int64)
        self.strides = np.array([math.prod(shape[k + 1:]) for k in range(len(shape))],
                                dtype=np.int64)
        self.offsets = offsets
        self.steps = move_steps(offsets, self.strides, self.pshape)  # (moves, 3)
        self.lengths = np.asarray(lengths, dtype=np.float64)
        self.tstart, self.tcells = tstart, tcells
        self.reverse = np.asarray(reverse, dtype=np.int64)
        self.mcost, self.mcover = move_types(offsets_vectors, self.lengths)
        self.cells = n
        #: the search's per-cell arrays and open list, allocated by its first search (a
        #: field whose paths are read off its potentials never needs them)
        self.g = self.parent = self.seen = self.hf = self.hg = self.hi = None
        self.blocked = np.zeros(1, dtype=np.uint64)
        self.use_blocked = False
        self.expanded = 0

    def _allocate(self) -> None:
        n = self.cells
        self.g = np.empty(n)  # read only where ``parent`` says a cell was seen
        self.parent = np.full(n, UNSEEN, dtype=np.int8)
        self.seen = np.empty(max(1024, n // 16), dtype=np.int64)
        self._heap(4096)

    def held_bytes(self) -> int:
        """Bytes of the arrays it holds (before its first search: the forbidden moves)."""
        arrays = (self.g, self.parent, self.seen, self.hf, self.hg, self.hi, self.blocked)
        return sum(a.nbytes for a in arrays if a is not None)

    def _heap(self, cap: int) -> None:
        self.hf = np.empty(cap)
        self.hg = np.empty(cap)
        self.hi = np.empty(cap, dtype=np.int64)

    def _grow_heap(self, hsize: int) -> None:
        hf, hg, hi = self.hf, self.hg, self.hi
        self._heap(2 * hf.size)
        self.hf[:hsize], self.hg[:hsize], self.hi[:hsize] = hf[:hsize], hg[:hsize], hi[:hsize]

    def block_edge(self, a: int, d: int) -> None:
        """Forbid the move ``a -> a + offsets[d]`` and its reverse (path repair)."""
        if not self.use_blocked:
            self.blocked = np.zeros(self.cells, dtype=np.uint64)
            self.use_blocked = True
        b = a + int(self.offsets[d])
        self.blocked[a] |= np.uint64(1) << np.uint64(d)
        self.blocked[b] |= np.uint64(1) << np.uint64(int(self.reverse[d]))

    def clear_blocks(self) -> None:
        self.blocked = np.zeros(1, dtype=np.uint64)
        self.use_blocked = False

    def _reset(self, start: int, nseen: int) -> None:
        if nseen > self.seen.size:
            self.parent.fill(UNSEEN)
        else:
            self.parent[self.seen[:nseen]] = UNSEEN
        self.parent[start] = UNSEEN

    def search(self, pot: np.ndarray, start: int, goal: int, should_stop=None,
               budget: int = 1 << 17, costs=None, radius: int = NO_RADIUS, toward=None):
        """Shortest path of flat cells from ``start`` to ``goal``.

        ``goal`` is one flat cell, or -1 for the nearest of several goal cells (every
        cell whose potential is 0: the wavefront was seeded from all of them).

        ``costs=None``: ``pot`` is the paper's wavefront (moves), ``g`` the Euclidean
        length and the heuristic the least length of that many moves (:func:`lp_bound`).
        ``costs`` given: ``pot`` holds distances of a
        :class:`~potplan.globalmap.ours.exact_distance.DistanceWave` and ``costs`` are its
        integer step costs (exact integer arithmetic, so ``f`` is constant along every
        shortest path), the heuristic is ``min(pot, radius)`` plus a fraction below one unit
        that grows with the distance from the straight start-goal line, and cells the
        incomplete wave has not settled (at or above ``radius``; with ``toward``, a
        :class:`~potplan.globalmap.ours.toward.TowardWave`'s, ``radius - toward_bound``,
        and they come after settled cells of equal ``f``) may be entered.  The
        fraction keeps the order of the integer ``f`` values (the path stays a shortest
        one) and makes A* follow, among the shortest paths, the one nearest the straight
        line, which shortcuts best (``smooth``); it costs a band of expansions along
        that line (on a 1024^2 random grid 2,600 expansions for a 1,250-cell path, where
        ties broken by ``g`` alone expand 1,250 but leave a path that shortcuts up to 2%
        longer).

        Returns
        -------
        CellPath or None
            The path as flat cells with the direction index that reached each cell
            (-1 for the start); None if no path exists.

        Raises
        ------
        TimeoutError
            When ``should_stop()`` became true before the search ended.
        """
        goal_xyz = np.array([(max(goal, 0) // s) % p for s, p in zip(self.strides, self.pshape)],
                            dtype=np.float64)
        start_xyz = np.array([(start // s) % p for s, p in zip(self.strides, self.pshape)]
                             + [1.0 / (2.0 * (float(self.pshape.sum()) + 1.0))],
                             dtype=np.float64)
        lengths = self.lengths if costs is None else np.asarray(costs, dtype=np.float64)
        if self.g is None:
            self._allocate()
        self.g[start] = 0.0
        self.parent[start] = START_DIR
        hsize = _push(self.hf, self.hg, self.hi, 0, 0.0, 0.0, start)
        prune = self._prune_at(pot, start, costs)
        nseen = 0
        self.expanded = 0
        try:
            while True:
                status, hsize, nseen, done, reached = astar_kernel(
                    pot, self.g, self.parent, self.seen, nseen, self.hf, self.hg, self.hi,
                    hsize, goal, goal_xyz, self.strides, self.pshape, self.offsets,
                    self.steps, lengths, self.tstart, self.tcells, self.blocked, self.use_blocked,
                    self.mcost, self.mcover, costs is not None, radius, start_xyz,
                    NO_TOWARD if toward is None else toward, prune, budget)
                self.expanded += done
                if status == FOUND:
                    return self._path(start, reached)
                if status == EXHAUSTED:
                    return None
                if status == GROW:
                    self._grow_heap(hsize)
                    continue
                if should_stop is not None and should_stop():
                    raise TimeoutError("A* stopped by the termination condition")
        finally:
            self._reset(start, nseen)

    def _prune_at(self, pot: np.ndarray, start: int, costs) -> float:
        """The ``f`` from which a neighbour need not be pushed (ours): with distances
        (``costs``) the start's potential ``U`` is the length of a path to the goal (a
        final or a tentative label), so no shortest path has a cell of integer ``g + h``
        above ``U``; ``h``'s fraction is below 1, so ``f >= U + 1`` is such a cell.  Those
        entries would come after the goal's (``f`` at most ``U``), so leaving them out
        changes no expansion.  Forbidden moves (path repair) make paths longer than ``U``:
        no pruning then, nor for the paper's wavefront (moves, not lengths)."""
        u = int(pot[start])
        if costs is None or self.use_blocked or not 0 <= u < UNREACHED:
            return math.inf
        return float(u + 1)

    def _path(self, start: int, goal: int) -> CellPath:
        return CellPath(*_trace(self.parent, self.offsets, goal))


@numba.njit(cache=True)
def _trace(parent, offsets, goal):
    """The path from the start to ``goal`` by the parents' directions: (cells, the
    direction that entered each; -1 at the start)."""
    n, c = 1, goal
    while True:  # its length first
        code = parent[c] - CLOSED if parent[c] >= CLOSED else parent[c]
        if code == START_DIR:
            break
        c -= offsets[code]
        n += 1
    cells = np.empty(n, dtype=np.int64)
    dirs = np.empty(n, dtype=np.int64)
    c = goal
    for k in range(n - 1, -1, -1):
        code = parent[c] - CLOSED if parent[c] >= CLOSED else parent[c]
        cells[k] = c
        dirs[k] = -1 if code == START_DIR else code
        if code != START_DIR:
            c -= offsets[code]
    return cells, dirs
