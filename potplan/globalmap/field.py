"""Step 5 of the paper's planner: the potential field over the filled grid (6.2.2.1,
6.2.2.4), and the A* that searches it (6.2.2.5).

:class:`PotentialField` holds the obstacle mask of a filled grid and the potentials to
the current goal, computed by one of the two waves of :mod:`potplan.globalmap.potentials`: the
exact path-metric distance (default, our extension; resumable and stopped as soon as the
query's start is settled) or the paper's integer wavefront.  Further queries to the same
goal reuse the potentials (and resume the wave when their start lies farther out).
"""

from __future__ import annotations

import time

import numba
import numpy as np

from .astar import AStarSearch
from .grid import GridSpec, neighbourhood
from .ours.exact_distance import DistanceWave
from .ours.readoff import read_off
from .ours.toward import TowardWave
from .potentials import (
    NO_RADIUS,
    OBSTACLE,
    OUTSIDE,
    UNREACHED,
    Potentials,
    Wavefront,
    WaveOrder,
    new_potential_array,
)


@numba.njit(cache=True, _nrt=False)
def _reset(pot, blocked):
    """Every cell UNREACHED or OBSTACLE (the padding is set by the caller)."""
    for i in range(pot.shape[0]):
        pot[i] = OBSTACLE if blocked[i] else UNREACHED


class PotentialField:
    """Obstacle grid plus the potentials for the current goal.

    Keeps the obstacle mask (1 byte a cell), one potential array (4 bytes) and the A*
    arrays (about 10 bytes) between queries.

    Parameters
    ----------
    spec : GridSpec
    directions : neighbour set (:func:`potplan.globalmap.grid.neighbourhood`)
    template : padded potential array of the filled grid (OBSTACLE, OUTSIDE, UNREACHED)
    potentials : :class:`Potentials`, what a cell's potential counts
    order : :class:`WaveOrder`, the order the exact wave settles cells in
    own_template : the field may write into ``template`` (its first wave then starts on
        it, not on a copy rebuilt from the mask); for callers that drop it after this
    read_off : with exact potentials, read the shortest path off them (ours,
        :mod:`potplan.globalmap.ours.readoff`) and run A* only when that gives up; False:
        A* always (the paper's search, 6.2.2.5)

    Attributes
    ----------
    wave_expanded : cells the wave settled for the last query (0 when it reused them)
    wave_time_s : seconds the wave took in the last query
    """

    def __init__(self, spec: GridSpec, directions: int, template: np.ndarray,
                 potentials: Potentials = Potentials.EXACT,
                 order: WaveOrder = WaveOrder.DISTANCE, own_template: bool = False,
                 read_off: bool = True):
        self.spec = spec
        self.read_off = bool(read_off)
        self.kind = Potentials(potentials)
        self.order = WaveOrder(order).resolve(spec.dim, directions)
        self.nb = neighbourhood(directions, spec.dim)
        if spec.pad < self.nb.radius:
            raise ValueError("grid padding is smaller than the neighbourhood radius")
        self.offsets = spec.offsets_flat(self.nb)
        self.tstart, self.tcells = spec.touched_flat(self.nb)
        self.lengths = np.asarray(self.nb.lengths)
        self.blocked_mask = (template == OBSTACLE).reshape(-1)
        flat = template.reshape(-1)
        self._unused = flat if own_template and np.shares_memory(flat, template) else None
        self.padded_shape = spec.padded_shape
        self.goal_cell = None
        self.pot: np.ndarray | None = None
        self._wave = None
        self.wave_expanded = 0
        self.wave_time_s = 0.0
        self.search = AStarSearch(self.padded_shape, self.offsets, self.lengths, self.tstart,
                                  self.tcells, self.nb.reverse, self.nb.offsets)

    @classmethod
    def from_occupancy(cls, occupied: np.ndarray, directions: int = 8, lo=None,
                       resolution: float = 1.0,
                       potentials: Potentials = Potentials.EXACT,
                       order: WaveOrder = WaveOrder.DISTANCE,
                       read_off: bool = True) -> PotentialField:
        """A field over a boolean occupancy array indexed ``[x, y(, z)]`` (True blocked)."""
        occupied = np.asarray(occupied, dtype=bool)
        dim = occupied.ndim
        nb = neighbourhood(directions, dim)
        lo = tuple(0.0 for _ in range(dim)) if lo is None else tuple(lo)
        spec = GridSpec(lo, float(resolution), occupied.shape, nb.radius)
        template = new_potential_array(spec.padded_shape, spec.pad)
        inner = tuple(slice(spec.pad, s - spec.pad) for s in spec.padded_shape)
        template[inner][occupied] = OBSTACLE
        return cls(spec, directions, template, potentials, order, own_template=True,
                   read_off=read_off)

    # -- the potentials ----------------------------------------------------------------
    @property
    def scale(self) -> int:
        """Potential units per cell (1 for the paper's wavefront: moves)."""
        return self._wave.scale if isinstance(self._wave, DistanceWave) else 1

    @property
    def radius(self) -> int:
        """Potentials below this are final; cells not settled yet are at least this far
        (NO_RADIUS once the wave is complete)."""
        return self._wave.radius if isinstance(self._wave, DistanceWave) else NO_RADIUS

    def settled(self, cell: int) -> bool:
        """The cell has its final, finite potential."""
        if isinstance(self._wave, DistanceWave):  # either order: the wave knows
            return self._wave.final(cell)
        return 0 <= int(self.pot[cell]) < UNREACHED

    def fresh_potentials(self) -> np.ndarray:
        """The filled grid before any wave: obstacles -1, padding and free cells infinite."""
        pot = np.empty(self.blocked_mask.size, np.int32)
        _reset(pot, self.blocked_mask)
        grid = pot.reshape(self.padded_shape)
        p = self.spec.pad
        for axis in range(self.spec.dim):
            index = [slice(None)] * self.spec.dim
            index[axis] = slice(0, p)
            grid[tuple(index)] = OUTSIDE
            index[axis] = slice(grid.shape[axis] - p, None)
            grid[tuple(index)] = OUTSIDE
        return pot

    def potentials(self, goal, should_stop=None, until=()) -> np.ndarray:
        """Flat potentials with ``goal`` at 0.

        ``goal`` is one flat cell or a tuple of them (a wave seeded from several goals:
        each cell's potential is that of the nearest goal).  The wave runs once per goal
        and, for exact distances, only until every cell of ``until`` is settled (all
        cells when ``until`` is empty); a later call for the same goal resumes it.

        Raises
        ------
        TimeoutError
            If ``should_stop()`` becomes true first.
        ValueError
            If a goal cell is not a free cell inside the workspace.
        """
        cells = sorted({int(g) for g in np.atleast_1d(goal)})
        goal = cells[0] if len(cells) == 1 else tuple(cells)
        t0 = time.perf_counter()
        if self.goal_cell != goal or self._wave is None:
            self._wave = None
            pot = self._unused if self._unused is not None else self.fresh_potentials()
            self._unused = None  # an owned template serves the first wave only
            if (pot[goal] != UNREACHED if isinstance(goal, int) else
                    np.any(pot[np.asarray(goal)] != UNREACHED)):
                self.pot = None
                raise ValueError("the goal cell is not a free cell inside the workspace")
            self.pot, self.goal_cell = pot, goal
            if self.kind is Potentials.EXACT:
                wave = TowardWave if self.order is WaveOrder.TOWARD else DistanceWave
                self._wave = wave(pot, goal, self.offsets, self.tstart, self.tcells,
                                  self.lengths, self.padded_shape)
            else:
                self._wave = Wavefront(pot, goal, self.offsets, self.tstart, self.tcells)
        before = self._wave.expanded
        if isinstance(self._wave, DistanceWave):
            finished = self._wave.run(until, should_stop)
        else:
            finished = self._wave.done or self._wave.run(should_stop)
        self.wave_expanded = self._wave.expanded - before
        self.wave_time_s = time.perf_counter() - t0 if self.wave_expanded else 0.0
        if not finished:
            raise TimeoutError("wavefront stopped by the termination condition")
        return self.pot

    def drop_potentials(self) -> None:
        """Forget the potentials (the next query recomputes them from scratch)."""
        self.pot, self._wave, self.goal_cell = None, None, None

    def shortest_cells(self, start: int, goal: int, should_stop=None):
        """A shortest path from ``start`` to ``goal`` (-1: any goal cell) over the current
        potentials: read off exact potentials from a settled start (``read_off``, ours:
        :func:`potplan.globalmap.ours.readoff.read_off`), else, or when that gives up,
        A* (:meth:`potplan.globalmap.astar.AStarSearch.search`).  ``search.expanded``
        counts the cells the one that answered expanded."""
        exact = isinstance(self._wave, DistanceWave)
        if exact and self.read_off and self._wave.final(start):
            path = read_off(self.search, self.pot, start, goal, self._wave.costs)
            if path is not None:
                return path
        return self.search.search(self.pot, start, goal, should_stop,
                                  costs=self._wave.costs if exact else None, radius=self.radius,
                                  toward=getattr(self._wave, "toward", None))

    def potential_grid(self) -> np.ndarray | None:
        """Potentials of the inside cells, indexed [x, y(, z)] (None before a query)."""
        if self.pot is None:
            return None
        p = self.spec.pad
        arr = self.pot.reshape(self.padded_shape)
        return arr[tuple(slice(p, s - p) for s in self.padded_shape)]

    def distance_grid(self) -> np.ndarray | None:
        """Potentials of the inside cells in cells (moves for the paper's wavefront),
        NaN where unreached or blocked, indexed [x, y(, z)]."""
        grid = self.potential_grid()
        if grid is None:
            return None
        out = grid.astype(float) / self.scale
        if isinstance(self._wave, DistanceWave):  # either order: the wave knows
            p = self.spec.pad
            final = self._wave.final_cells().reshape(self.padded_shape)
            final = final[tuple(slice(p, s - p) for s in self.padded_shape)]
        else:
            final = (grid >= 0) & (grid < UNREACHED)
        out[~final] = np.nan
        return out

    def bytes_per_cell(self) -> float:
        """Memory held per inside cell by the field and its A* (measured from arrays)."""
        held = self.blocked_mask.nbytes + self.search.held_bytes()
        if self.pot is not None:
            held += self.pot.nbytes
        w = self._wave
        for name in ("buckets", "queue"):
            arr = getattr(w, name, None)
            if arr is not None:
                held += arr.nbytes
        for name in ("heap", "ring"):  # TowardWave's open list
            held += sum(a.nbytes for a in getattr(w, name, None) or ())
        return held / self.spec.cells
