"""The exact wave ordered toward the query's start (our extension of the paper's
wavefront, 6.2.2.1; not in Gupta & Jaiswal 2013).

The paper's wave, and :class:`potplan.globalmap.ours.exact_distance.DistanceWave`, settle
cells in order of their distance to the goal, so a query whose start lies at distance
``D`` settles every cell nearer than ``D``: in a 3D volume with the start across it,
nearly all of them (428,069 of 541,008 cells on ``scenes/3d/boxes150.yaml`` for a path of
199 cells).  :class:`TowardWave` settles them in order of distance plus a consistent lower
bound of the distance to the start (:func:`potplan.globalmap.potentials.toward_bound`):
A* run from the goal toward the start, on the same cells, moves and integer costs.  With
a consistent bound every cell it closes has its exact distance (the same potential as
the distance-ordered wave's), and a cell it has not closed is at least ``F - bound(cell)``
away, ``F`` the least key of its open list: :meth:`TowardWave.final` and the cap of the
search's heuristic (``AStarSearch.search`` with ``toward``) use that in place of the
distance-ordered wave's radius.  Both hold for any consistent bound, so a later query
with another start re-keys the open list to the new bound and resumes (the closed cells
stay exact); a run to completion is Dijkstra's algorithm (bound 0).

Deviation: the potentials of the cells it leaves unclosed are not computed; where a
caller needs the whole map (the paper's descent rule, a complete wave) it runs to
completion as before.  The open list: with the 2D 8 moves (sides below 2**15 cells) a
ring of buckets a quarter of a unit move wide
(:mod:`potplan.globalmap.ours.toward_ring`, its kernel written out; the query on the
1024^2 random map of ``benchmarks/perf/potplan_grid.py`` settles 258,103 cells in ~10
ms, against the distance order's 890,871 in ~29 ms); otherwise a
radix heap (:mod:`potplan.globalmap.ours.radix_heap`: A*'s keys never decrease), about
five times the bucket ring's cost per cell, which pays where the bound is tight (3D:
``scenes/3d/boxes150.yaml`` 399 cells).  ``PotentialAStarConfig.wave_order`` ``auto``
picks this wave in 3D and with the 2D 8 moves, the distance order with 4, 16 or more
2D moves (the heap kernel there: 2D maps of scattered obstacles settle fewer cells
but take longer).  The search over
its potentials puts unsettled cells after settled ones of equal ``f`` (half a unit, see
``AStarSearch.search``); without that the bound's ties (every cell reachable by a
straight free-space path) made it expand ten times the path's cells.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..grid import move_steps
from ..potentials import (
    EUCLID_BOUND,
    MOVES26_BOUND,
    NO_RADIUS,
    NO_TOWARD,
    OCTILE_BOUND,
    UNREACHED,
    bound_of_offset,
    move_allowed,
    toward_bound,
)
from .bucket_ring import DISTANCE_LIMIT, EXHAUSTED, GROW, OVERFLOW, RUNNING, SETTLED, free_value
from .exact_distance import DistanceWave, Kernel, wave_geometry
from .radix_heap import COUNT, LAST, entries, grown, new_heap, pop, push, room
from .toward_ring import (
    SIDE_LIMIT,
    _pack,
    _unpack,
    grown_ring,
    new_ring,
    offset_of,
    ring_capacity,
    ring_kernel,
    ring_rekey,
    ring_size,
    ring_width_shift,
    targets_final,
)
from .wave_geometry import geometry_key, memo


@numba.njit(cache=True)
def toward_kernel(pot, keys, cells, aux, nxt, heads, meta, state, costs, offsets, vectors,
                  need, tstart, tcells, toward, strides, pshape, targets, budget):
    """A* from the goal cells over the flat potential array, keyed by ``f`` = distance +
    ``toward_bound`` in a radix heap (:mod:`potplan.globalmap.ours.radix_heap`: among
    equal ``f`` the last pushed first, i.e. deeper); returns (status, cells closed).

    An entry whose key no longer matches its cell's potential is stale and skipped.
    ``state[0]`` is the key ``f`` of the last cell closed (every key left is at least
    that: the bound is consistent).  ``vectors``: the moves as (moves, 3) coordinate
    steps; each entry carries its cell's offset from the target (``_pack``), so no
    bound needs a division.  Statuses as the bucket kernels':
    SETTLED once every target is final (tested every 8 cells closed), RUNNING after
    ``budget`` entries, EXHAUSTED, GROW (the pool needs room: enlarge and call again),
    OVERFLOW.
    """
    moves = offsets.shape[0]
    top = np.int64(costs.max())
    pn = np.empty(moves, dtype=pot.dtype)
    done = popped = 0
    if targets_final(pot, targets, toward, strides, pshape, state[0]):
        return SETTLED, done
    while meta[3] > 0:
        if not room(keys, meta, moves):
            return GROW, done
        if popped >= budget:
            return RUNNING, done
        f, c, p = pop(keys, cells, aux, nxt, heads, meta)
        popped += 1
        dc = np.int64(pot[c])
        x, y, z = _unpack(p)
        if dc + bound_of_offset(x, y, z, toward) != f:
            continue  # stale: the cell was reached by a shorter path since
        if dc + top > DISTANCE_LIMIT:
            return OVERFLOW, done  # the caller starts again at a smaller scale
        state[0] = f
        done += 1
        free = np.int64(0)
        if need[0] >= 0:
            for d in range(moves):
                v = pot[c + offsets[d]]
                pn[d] = v
                free |= np.int64(free_value(v)) << d
        for d in range(moves):
            n = c + offsets[d]
            nd = dc + costs[d]
            if need[0] >= 0:
                ok = (free & need[d]) == need[d] and nd < pn[d]
            else:
                ok = free_value(pot[n]) and nd < pot[n] and move_allowed(pot, c, d, tstart,
                                                                          tcells)
            if ok:
                pot[n] = nd
                a, b, e = x + vectors[d, 0], y + vectors[d, 1], z + vectors[d, 2]
                push(keys, cells, aux, nxt, heads, meta, nd + bound_of_offset(a, b, e, toward),
                     n, _pack(a, b, e))
        if (done & 7) == 0 and targets_final(pot, targets, toward, strides, pshape, state[0]):
            return SETTLED, done
    return EXHAUSTED, done


@numba.njit(cache=True)  # it allocates (entries): reference counting stays on
def rekey(pot, keys, cells, aux, nxt, heads, meta, old, new, strides, pshape):
    """The open list keyed by the bound ``new`` instead of ``old`` (stale entries
    dropped); returns the least new key (-1 when the list is empty)."""
    ok, oc, _ = entries(keys, cells, aux, nxt, heads, meta)
    least = np.int64(-1)
    m = 0
    for i in range(ok.shape[0]):
        g = np.int64(pot[oc[i]])
        if ok[i] != g + toward_bound(oc[i], old, strides, pshape):
            continue
        ok[m] = g + toward_bound(oc[i], new, strides, pshape)
        oc[m] = oc[i]
        least = ok[m] if least < 0 else min(least, ok[m])
        m += 1
    meta[LAST] = max(least, 0)
    for i in range(m):
        push(keys, cells, aux, nxt, heads, meta, ok[i], oc[i],
             offset_of(oc[i], new, strides, pshape))
    return least


@numba.njit(cache=True)
def final_mask(pot, toward, strides, pshape, f):
    """Cells with a final potential: finite and potential + bound <= ``f``."""
    out = np.zeros(pot.shape[0], dtype=np.bool_)
    for c in range(pot.shape[0]):
        v = np.int64(pot[c])
        out[c] = 0 <= v < UNREACHED and v + toward_bound(c, toward, strides, pshape) <= f
    return out


_BOUNDS = {Kernel.OCTILE: OCTILE_BOUND, Kernel.MOVES26: MOVES26_BOUND}


_GEOMETRY: dict[tuple, tuple] = {}  # _toward_geometry by neighbourhood and grid


def _toward_geometry(offsets, tstart, tcells, lengths, shape) -> tuple:
    """What a toward wave works out from its neighbourhood and grid alone, once per pair:
    the grid's shape and strides (int64 arrays), the bound's kind, the moves as
    coordinate steps, (stride, side) per axis, and the pair's :func:`wave_geometry`;
    shared by every wave of the pair, never written."""

    def compute():
        base = wave_geometry(offsets, tstart, tcells, lengths, shape)
        dims = tuple(int(v) for v in shape)
        grid_shape = np.asarray(dims, dtype=np.int64)
        strides = np.array([math.prod(dims[k + 1:]) for k in range(len(dims))], dtype=np.int64)
        return (grid_shape, strides, _BOUNDS.get(base[3], EUCLID_BOUND),
                move_steps(offsets, strides, grid_shape),
                tuple(zip(strides.tolist(), dims)),  # (stride, side) per axis, as ints
                base)

    return memo(_GEOMETRY, geometry_key(offsets, tstart, tcells, lengths, shape), compute)


class TowardWave(DistanceWave):
    """:class:`DistanceWave`'s potentials, settled toward the targets of each ``run``
    (our extension: A* from the goal, see the module).  Same parameters; ``radius`` is
    the least key ``F`` of the open list, and a cell is final (:meth:`final`) when its
    potential plus :attr:`toward`'s bound is at most ``F``.

    Examples
    --------
    >>> from potplan.globalmap.grid import GridSpec, neighbourhood
    >>> from potplan.globalmap.potentials import new_potential_array
    >>> g = GridSpec((0.0, 0.0), 1.0, (40, 40), pad=1)
    >>> nb = neighbourhood(8)
    >>> pot = new_potential_array(g.padded_shape, 1).reshape(-1)
    >>> w = TowardWave(pot, g.flat((0, 0)), g.offsets_flat(nb), *g.touched_flat(nb),
    ...                nb.lengths, g.padded_shape)
    >>> w.run([g.flat((30, 10))]), round(float(pot[g.flat((30, 10))]) / w.scale, 4)
    (True, 34.1421)
    >>> w.expanded < 100  # the distance-ordered wave settles ~1,300 cells for this
    True
    """

    def __init__(self, pot, goal, offsets, tstart, tcells, lengths, shape, **kw):
        (self.grid_shape, self.grid_strides, self.bound_kind, self.vectors, self._axes,
         base) = _toward_geometry(offsets, tstart, tcells, lengths, shape)
        super().__init__(pot, goal, offsets, tstart, tcells, lengths, shape, geometry=base,
                         **kw)

    def _start_over(self) -> None:
        self._restart_costs()
        self.buckets = None  # a radix heap instead of the bucket ring
        goals = self.goals
        self.heap = new_heap(1 << max(10, int(2 * len(goals) + 2 * len(self.offsets))
                                      .bit_length()))
        for g in goals:  # distance 0, bound 0, no target yet: its offset is its position
            push(*self.heap, 0, int(g), offset_of(int(g), NO_TOWARD, self.grid_strides,
                                                  self.grid_shape))
        #: 2D 8 moves: the ring of narrow buckets (``toward_ring``), the heap its overflow
        self.ring = None
        if self.kernel is Kernel.OCTILE and int(self.grid_shape.max()) < SIDE_LIMIT:
            self.ring_shift = ring_width_shift(self.shift)
            self.ring = new_ring(ring_size(self.class_costs[1], self.ring_shift),
                                 ring_capacity(self.pot.size))
        targets = getattr(self, "_targets", ())  # a restart keeps the targets it had
        self.toward = NO_TOWARD.copy()  # no targets yet: bound 0
        self._targets = ()
        # F (none closed yet), and the ring's lowest bucket and the heap's least key
        self.state = np.array([-1, 0, 0], dtype=np.int64)
        if targets:
            self._retarget(np.asarray(targets, dtype=np.int64))

    def bound_for(self, targets) -> np.ndarray:
        """The ``toward`` array for these target cells (none: NO_BOUND): the bound to the
        first, less the largest bound between it and the others (so it is a lower bound
        to each)."""
        out = NO_TOWARD.copy()
        if len(targets) == 0:
            return out
        c1, c2, c3 = self.class_costs
        t0 = int(targets[0])
        xyz = [(t0 // s) % p for s, p in self._axes]
        out[:5] = (self.bound_kind, 0, c1, c2, c3)
        out[5:5 + len(xyz)] = xyz
        out[1] = max(int(toward_bound(int(t), out, self.grid_strides, self.grid_shape))
                     for t in targets)
        return out

    @property
    def radius(self) -> int:
        """``F``: every cell not final is at least ``F - bound`` away (NO_RADIUS once the
        wave is complete)."""
        return NO_RADIUS if self.done else int(self.state[0])

    def final(self, cell: int) -> bool:
        """The cell has its final, finite potential."""
        v = int(self.pot[cell])
        if not 0 <= v < UNREACHED:
            return False
        return self.done or v + int(toward_bound(cell, self.toward, self.grid_strides,
                                                 self.grid_shape)) <= int(self.state[0])

    def final_cells(self) -> np.ndarray:
        """:meth:`final` of every cell, as a flat boolean array."""
        f = NO_RADIUS if self.done else int(self.state[0])
        return final_mask(self.pot, self.toward, self.grid_strides, self.grid_shape, f)

    def run(self, targets=(), should_stop=None, budget: int = 1 << 18) -> bool:
        """:meth:`DistanceWave.run`, the open list first re-keyed when the targets
        changed."""
        targets = np.asarray(targets, dtype=np.int64)
        if not self.done and tuple(targets.tolist()) != self._targets:
            self._retarget(targets)
        return super().run(targets, should_stop, budget)

    def _kernel(self, targets, budget):
        if self.ring is not None:
            c1, c2, _ = self.class_costs
            return ring_kernel(self.pot, *self.ring, *self.heap, self.state, self.ring_shift,
                               c1, c2, self.row, self.toward, self.grid_strides,
                               self.grid_shape, targets, budget)
        return toward_kernel(self.pot, *self.heap, self.state, self.costs, self.offsets,
                             self.vectors, self.need, self.tstart, self.tcells, self.toward,
                             self.grid_strides, self.grid_shape, targets, budget)

    def _release(self) -> None:
        self.heap = self.ring = None  # the wave is complete: release the open list

    def _grow(self) -> None:
        if self.ring is not None:
            self.ring = grown_ring(self.ring)
        else:
            self.heap = grown(self.heap)

    def _retarget(self, targets) -> None:
        new = self.bound_for(targets)
        if self.ring is not None:  # sets the state itself (F, the bucket, the heap's least)
            while self.heap[0].size < int(self.heap[-1][COUNT] + self.ring[1].sum()):
                self.heap = grown(self.heap)
            ring_rekey(self.pot, *self.ring, *self.heap, self.state, self.ring_shift,
                       self.toward, new, self.grid_strides, self.grid_shape)
        else:
            least = rekey(self.pot, *self.heap, self.toward, new, self.grid_strides,
                          self.grid_shape)
            if least >= 0:  # F: the least key (the bound changed: the last F does not hold)
                self.state[0] = least
        self.toward = new
        self._targets = tuple(int(t) for t in targets)
