"""The shortest path read off exact potentials (our extension of the paper's A*, 6.2.2.5;
not in Gupta & Jaiswal 2013).

The paper searches its potential field with A*.  With the exact distance potentials
(:mod:`potplan.globalmap.ours.exact_distance`, :mod:`potplan.globalmap.ours.toward`) the
potential of every cell the search needs is already the length of its shortest path to
the goal, so no search is needed: from the start, step to a neighbour ``n`` by an
allowed move ``d`` (the wave's moves: no corner cutting) with

    pot[n] + cost[d] == pot[c]          (a *tight* move, integer costs: exact)

until a cell of potential 0 (a goal).  Why every such step stays on a shortest path:
the potential is an upper bound of each reached cell's distance ``D`` and exact where
it is final, and the start's cell is final when the read-off begins (the planner joins
the start only to a settled cell).  If ``pot[c] = D(c)``, a tight ``n`` has
``D(c) <= D(n) + cost <= pot[n] + cost = pot[c] = D(c)``, so ``pot[n] = D(n)`` and the
move lies on a shortest path; by induction the whole walk does, and each step lowers
the potential, so it ends.  A tight move always exists: the cell ``p`` whose expansion
last lowered ``pot[c]`` had, then, ``pot[p] + cost = pot[c] = D(c)``; its potential can
only have fallen since and never below ``D(p)``, and ``D(p) + cost >= D(c)``, so
``pot[p] = D(p)`` and the move is tight now (and allowed: the wave made it).  A* would
return a path of the same length; it costs one heap operation per cell pushed (~200 ns
a cell expanded on a 1024^2 random grid, ``benchmarks/perf/potplan_grid.py``) where the
read-off looks at each path cell's neighbours once.

Which shortest path: only cells the wave has settled carry exact potentials, so the walk
follows them.  With the wave toward the start (``WaveOrder.TOWARD``, the 2D default)
that is a thin lens shaped by the wave's own order: on a free grid the straight moves
come first, then the diagonals (two legs), where potplan's A* on the same potentials
(its tie-break, :meth:`~potplan.globalmap.astar.AStarSearch.search`) follows the straight
start-goal line in a staircase.  Where several tight moves lead to settled cells (every
cell nearer the goal than the start is settled in the distance order), ties go to the
neighbour nearest that line.  The two paths have the same length; A*'s shortcuts better,
so the planner keeps A* when it smooths (``PotentialAStarConfig.reads_off``).

Forbidden moves (path repair, :meth:`~potplan.globalmap.astar.AStarSearch.block_edge`)
are skipped; when they leave a cell no tight move, the read-off gives up (the shortest
path of the repaired graph can be longer than the potentials say) and the caller runs
A* (:meth:`potplan.globalmap.field.PotentialField.shortest_cells`).
"""

from __future__ import annotations

import numba
import numpy as np

from ..grid import CellPath
from ..potentials import UNREACHED, move_allowed


@numba.njit(cache=True, _nrt=False)
def _line_offset(x, y, z, sx, sy, sz, ux, uy, uz):
    """The squared cross product of ``(x, y, z) - s`` with the line's direction ``u``: the
    squared distance from the line times ``|u|^2`` (the same factor for every cell)."""
    px, py, pz = x - sx, y - sy, z - sz
    cx, cy, cz = py * uz - pz * uy, pz * ux - px * uz, px * uy - py * ux
    return cx * cx + cy * cy + cz * cz


@numba.njit(cache=True, _nrt=False)
def _xyz(cell, strides, pshape):
    """A flat cell's coordinates, three of them (0 past the grid's dimension)."""
    x = (cell // strides[0]) % pshape[0]
    y = (cell // strides[1]) % pshape[1]
    z = (cell // strides[2]) % pshape[2] if strides.shape[0] > 2 else np.int64(0)
    return x, y, z


@numba.njit(cache=True)
def read_off_kernel(pot, start, goal, strides, pshape, offsets, steps, costs, tstart, tcells,
                    blocked, use_blocked):
    """Walk tight moves from ``start`` to a cell of potential 0 (``goal``, or any goal
    cell when ``goal`` is -1).  Returns the cells and the moves entering them (-1 at the
    start); empty arrays when the start has no finite potential, a cell has no tight move
    left (forbidden moves), or the walk reaches another goal than ``goal``."""
    none = np.empty(0, dtype=np.int64)
    pc = np.int64(pot[start])
    if pc < 0 or pc >= UNREACHED:
        return none, none
    # a shortest path has at most one cell per unit of potential (the cheapest move's cost)
    size = pc // costs.min() + 2
    cells, dirs = np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64)
    c = start
    sx, sy, sz = _xyz(start, strides, pshape)
    gx, gy, gz = _xyz(goal if goal >= 0 else start, strides, pshape)
    ux, uy, uz = gx - sx, gy - sy, gz - sz
    x, y, z = sx, sy, sz
    cells[0], dirs[0] = c, -1
    n = 1
    while pc > 0:
        if n >= size:
            return none, none
        best, best_off = -1, np.int64(0)
        for d in range(offsets.shape[0]):
            m = c + offsets[d]
            pm = np.int64(pot[m])
            if pm < 0 or pm + costs[d] != pc:
                continue
            if use_blocked and (blocked[c] >> np.uint64(d)) & np.uint64(1):
                continue
            if not move_allowed(pot, c, d, tstart, tcells):
                continue
            off = _line_offset(x + steps[d, 0], y + steps[d, 1], z + steps[d, 2],
                               sx, sy, sz, ux, uy, uz)
            if best < 0 or off < best_off:
                best, best_off = d, off
        if best < 0:
            return none, none
        c += offsets[best]
        x, y, z = x + steps[best, 0], y + steps[best, 1], z + steps[best, 2]
        pc -= costs[best]
        cells[n], dirs[n] = c, best
        n += 1
    if goal >= 0 and c != goal:
        return none, none
    return cells[:n], dirs[:n]


def read_off(search, pot: np.ndarray, start: int, goal: int, costs: np.ndarray):
    """The path of :func:`read_off_kernel` (a :class:`~potplan.globalmap.grid.CellPath`,
    as A*'s), or None when it gave up.  ``search``: the field's
    :class:`~potplan.globalmap.astar.AStarSearch` (its grid, moves and forbidden moves);
    ``costs``: the wave's integer move costs (int64).  Sets ``search.expanded`` to the
    cells the walk looked around (the path's cells)."""
    cells, moves = read_off_kernel(pot, start, goal, search.strides, search.pshape,
                                   search.offsets, search.steps, costs, search.tstart,
                                   search.tcells, search.blocked, search.use_blocked)
    search.expanded = cells.shape[0]
    return CellPath(cells, moves) if cells.shape[0] else None
