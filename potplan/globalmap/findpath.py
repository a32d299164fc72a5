"""Steps 6 and 7 of the paper's planner: "Procedure Find Path" (Gupta & Jaiswal 2013,
Section 6.2.2.5).

On a filled grid with its wavefront potentials (:class:`potplan.globalmap.pipeline.PotentialField`):
fail when the potential at the start or the goal is infinite or negative, else search
the potentials with A* (or the paper's descent rule) and certify every segment of the
result with an exact test, forbidding failing moves and searching again (the repair
described in :mod:`potplan.globalmap.pipeline`).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from .descent import descent
from .grid import CellPath
from .grown import first_blocked
from .pipeline import MODES, PotentialField
from .potentials import WaveOrder


@dataclass
class FindPathResult:
    """Outcome of one query.

    status : "exact" (certified path), "invalid_start", "invalid_goal", "no_path",
        "uncertified" (no path passed the exact checks), or "timeout".
    reason : a sentence saying why, for every status but "exact".
    path : world points from the start to the goal (empty unless "exact").
    """

    status: str
    reason: str = ""
    path: list = field(default_factory=list)
    cells: int = 0
    expanded: int = 0
    wave_expanded: int = 0
    repairs: int = 0
    certify_s: float = 0.0  # seconds in the exact checks of the grid paths (and repairs)
    start_potential: float | None = None  # in cells (moves for the paper's wavefront)
    direct: bool = False  # found by the direct connection (potplan.globalmap.ours.direct)

    @property
    def solved(self) -> bool:
        return self.status == "exact"


_BLOCK = {d: [tuple(int(x) for x in off) for off in itertools.product((-1, 0, 1), repeat=d)]
          for d in (2, 3)}


def _candidates(field_: PotentialField, q):
    """Flat cells to join a state to: its own cell, then its neighbours by distance
    (computed only when the own cell is not taken; equal distances in the block's
    order)."""
    spec = field_.spec
    own = spec.cell_of(q)
    yield spec.flat(own)
    yield from _neighbours_by_distance(spec, own, q)


class _Joins:
    """:func:`_candidates` of a state, computed as far as they are read: the own cell
    (``own``, a list of one), then the neighbours by distance once an iteration or
    :meth:`all` needs them."""

    def __init__(self, field_: PotentialField, q):
        self._rest = _candidates(field_, q)
        self.own = [next(self._rest)]
        self._seen = list(self.own)

    def __iter__(self):
        yield from self._seen
        for c in self._rest:
            self._seen.append(c)
            yield c

    def all(self) -> list[int]:
        """Every candidate, in order."""
        for _ in self:
            pass
        return self._seen


def _neighbours_by_distance(spec, own: tuple, q) -> list[int]:
    """The flat cells of ``own``'s block inside the grid, ``own`` left out, nearest to
    ``q`` first: each centre is :meth:`GridSpec.center_of`'s, each distance
    ``math.dist``'s, the sort stable (one pass of plain arithmetic: no tuple per
    coordinate)."""
    lo, res, shape, pad, strides = spec.lo, spec.resolution, spec.shape, spec.pad, spec.strides
    keyed = []
    if spec.dim == 2:  # the same arithmetic, unrolled
        (i0, j0), (nx, ny), (lx, ly), (sx, sy) = own, shape, lo, strides
        for k, (di, dj) in enumerate(_BLOCK[2]):
            i, j = i0 + di, j0 + dj
            if (di or dj) and 0 <= i < nx and 0 <= j < ny:
                keyed.append((math.dist((lx + (i + 0.5) * res, ly + (j + 0.5) * res), q), k,
                              (i + pad) * sx + (j + pad) * sy))
        keyed.sort()
        return [flat for _, _, flat in keyed]
    for k, off in enumerate(_BLOCK[spec.dim]):
        cell = [o + d for o, d in zip(own, off)]
        if not any(off) or not all(0 <= c < n for c, n in zip(cell, shape)):
            continue
        centre = [lo[a] + (c + 0.5) * res for a, c in enumerate(cell)]
        flat = sum((c + pad) * s for c, s in zip(cell, strides))
        keyed.append((math.dist(centre, q), k, flat))
    keyed.sort()
    return [flat for _, _, flat in keyed]


def _join(field_: PotentialField, q, checker, usable, candidates=None) -> int | None:
    """The cell a state joins the grid at: certified segment, usable potential."""
    for c in _candidates(field_, q) if candidates is None else candidates:
        if usable(c) and checker.segment_free(q, field_.spec.center_of(field_.spec.unflat(c))):
            return c
    return None


def compress(points: list) -> list:
    """Drop intermediate points of straight runs (same direction), keeping the ends.

    >>> compress([(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 1)])
    [(0, 0), (2, 0), (2, 2), (1, 1)]
    """
    if len(points) <= 2:
        return list(points)
    keep = _corners(np.asarray(points, dtype=float))
    return [points[i] for i in np.flatnonzero(keep).tolist()]


@numba.njit(cache=True)
def _corners(p):
    """Which points of a polyline to keep: both ends, and every point where the
    direction turns (cross product above 1e-12 of the legs' lengths' product, or the
    legs point back)."""
    n, dim = p.shape
    keep = np.ones(n, dtype=np.bool_)
    u, v = np.zeros(3), np.zeros(3)  # the legs, in place (no array a point)
    for i in range(1, n - 1):
        uu = vv = uv = 0.0
        for k in range(dim):
            u[k] = p[i, k] - p[i - 1, k]
            v[k] = p[i + 1, k] - p[i, k]
            uu += u[k] * u[k]
            vv += v[k] * v[k]
            uv += u[k] * v[k]
        if dim == 3:
            cx = u[1] * v[2] - u[2] * v[1]
            cy = u[2] * v[0] - u[0] * v[2]
            cz = u[0] * v[1] - u[1] * v[0]
            cross = math.sqrt(cx * cx + cy * cy + cz * cz)
        else:
            cross = abs(u[0] * v[1] - u[1] * v[0])
        scale = max(1.0, math.sqrt(uu) * math.sqrt(vv))
        keep[i] = cross > 1e-12 * scale or uv < 0
    return keep


def shortcut(points: list, checker) -> list:
    """Any-angle smoothing: from each kept point jump to the farthest point reachable by
    a certified straight segment."""
    if len(points) <= 2:
        return list(points)
    out = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1 and not checker.segment_free(points[i], points[j]):
            j -= 1
        out.append(points[j])
        i = j
    return out


def find_path(field_: PotentialField, start, goal, checker, *, mode: str = "astar",
              smooth: bool = False, max_repairs: int = 200, should_stop=None,
              descent_weights=(0.5, 0.25)) -> FindPathResult:
    """The paper's "Procedure Find Path" on a filled grid, with certified output.

    Parameters
    ----------
    field_ : PotentialField
    start : sequence of float (world coordinates)
    goal : sequence of float, or a list of such points (several goals: the wavefront is
        seeded from every goal's cell and the path ends at whichever goal A* reaches; a
        goal in collision or off the grid is skipped, all of them: INVALID_GOAL)
    checker : object with ``state_free(q)`` and ``segment_free(a, b)``
    mode : "astar" (shortest path for the neighbour set) or "descent" (the paper's
        motion rule)
    smooth : shortcut the grid path with certified straight segments
    max_repairs : how many failing moves may be forbidden before giving up
    should_stop : callable polled between slices of work (OMPL's ptc)
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    start = tuple(float(x) for x in start)
    goals = _goal_points(goal)
    if not checker.state_free(start):
        return FindPathResult("invalid_start", "the start state is in collision or outside "
                                               "the workspace")
    spec = field_.spec
    goal_of_cell = _goal_cells(field_, goals, checker)
    if isinstance(goal_of_cell, FindPathResult):
        return goal_of_cell
    goal_cell = next(iter(goal_of_cell)) if len(goal_of_cell) == 1 else -1  # -1: any goal
    # the wave stops once the cells the start may join are settled (exact potentials;
    # the descent rule reads potentials all the way, so it waits for the whole wave)
    joins = _Joins(field_, start)
    toward = field_.order is WaveOrder.TOWARD
    # a wave ordered toward the start (ours) settles the start's own cell first and the
    # cells behind it only after a lens around the path: the others when that one fails
    first = () if mode == "descent" else joins.own if toward else joins.all()
    try:
        pot = field_.potentials(tuple(goal_of_cell), should_stop, first)
        start_cell = _join(field_, start, checker, field_.settled, joins)
        if start_cell is None and mode != "descent" and len(first) < len(joins.all()):
            pot = field_.potentials(tuple(goal_of_cell), should_stop, joins.all())
            start_cell = _join(field_, start, checker, field_.settled, joins)
    except TimeoutError as e:
        return FindPathResult("timeout", str(e))
    if start_cell is None:
        own = spec.flat(spec.cell_of(start))
        value = int(pot[own])
        why = ("negative (inside a grown obstacle at this resolution)" if value < 0
               else "infinite (the goal cannot be reached from the start)")
        return FindPathResult("no_path", f"potential at the start is {why}",
                              wave_expanded=field_.wave_expanded,
                              start_potential=-1.0 if value < 0 else math.inf)
    result = FindPathResult("no_path", start_potential=int(pot[start_cell]) / field_.scale,
                            wave_expanded=field_.wave_expanded)
    search = field_.search
    search.clear_blocks()
    try:
        for _ in range(max_repairs + 1):
            if mode == "astar":
                cells = field_.shortest_cells(start_cell, goal_cell, should_stop)
            else:
                cells = descent(pot, start_cell, goal_cell, field_.offsets, field_.lengths,
                                field_.tstart, field_.tcells, *descent_weights,
                                blocked=search.blocked if search.use_blocked else None,
                                scale=field_.scale)
            result.expanded += search.expanded if mode == "astar" else len(cells or ())
            if cells is None:
                result.reason = ("no path between the start and goal cells" if mode == "astar"
                                 else "the descent rule got stuck or looped")
                if result.repairs:
                    result.status = "uncertified"
                    result.reason += f" after forbidding {result.repairs} moves that failed " \
                                     "the exact check"
                return result
            centres = spec.centers_of_flat(cells.cells)
            t_check = time.perf_counter()
            bad = _first_bad_move(cells, centres, checker)
            result.certify_s += time.perf_counter() - t_check
            if bad is None:
                reached = goal_of_cell[int(cells.cells[-1])]
                points = shortcut([tuple(p) for p in _path_points(
                    start, centres, reached).tolist()], checker) if smooth \
                    else _corner_points(start, centres, reached)
                result.status, result.path, result.cells = "exact", points, len(cells)
                return result
            search.block_edge(*bad)
            result.repairs += 1
            if should_stop is not None and should_stop():
                return FindPathResult("timeout", "stopped during path repair")
    except TimeoutError as e:
        return FindPathResult("timeout", str(e), wave_expanded=field_.wave_expanded)
    result.status = "uncertified"
    result.reason = f"gave up after forbidding {max_repairs} moves that failed the exact check"
    return result


def _goal_points(goal) -> list[tuple]:
    """One goal point or a list of them, as a list of float tuples."""
    arr = np.asarray(goal, dtype=float)
    rows = arr.reshape(1, -1) if arr.ndim == 1 else arr
    return [tuple(float(x) for x in row) for row in rows]


def _goal_cells(field_: PotentialField, goals: list[tuple], checker):
    """Goal cell -> goal point (the first goal joining each cell), or the failure."""
    blocked = field_.blocked_mask
    out: dict[int, tuple] = {}
    free = [g for g in goals if checker.state_free(g)]
    for g in free:
        c = _join(field_, g, checker, lambda c: not blocked[c])
        if c is not None:
            out.setdefault(c, g)
    if out:
        return out
    several = len(goals) > 1
    if not free:
        return FindPathResult("invalid_goal", ("every goal state is" if several else
                                               "the goal state is") +
                              " in collision or outside the workspace")
    return FindPathResult("invalid_goal", "potential at the goal is negative: its cell "
                                          "and every neighbouring cell reachable from it "
                                          "lie in grown obstacles at this resolution" +
                          (f" (all {len(goals)} goals)" if several else ""))


def _path_points(start, centres: np.ndarray, reached) -> np.ndarray:
    """The start, the cells' centres and the goal reached, as one (n, d) array without
    repeated consecutive points (the start or goal at its cell's centre)."""
    return _polyline(np.asarray(start, dtype=float), centres, np.asarray(reached, dtype=float))


def _corner_points(start, centres: np.ndarray, reached) -> list:
    """:func:`compress` of :func:`_path_points`, as a list of tuples (one compiled
    call)."""
    pts = _corner_polyline(np.asarray(start, dtype=float), centres,
                           np.asarray(reached, dtype=float))
    return [tuple(p) for p in pts.tolist()]


@numba.njit(cache=True)
def _polyline(start, centres, goal):
    """The start, the centres and the goal, a point equal to the one before it dropped."""
    n, dim = centres.shape[0] + 2, centres.shape[1]
    pts = np.empty((n, dim))
    for k in range(dim):
        pts[0, k] = start[k]
        pts[n - 1, k] = goal[k]
    for i in range(n - 2):
        for k in range(dim):
            pts[i + 1, k] = centres[i, k]
    m = 1
    for i in range(1, n):
        same = True
        for k in range(dim):
            same = same and pts[i, k] == pts[m - 1, k]
        if not same:
            for k in range(dim):
                pts[m, k] = pts[i, k]
            m += 1
    return pts[:m].copy()


@numba.njit(cache=True)
def _corner_polyline(start, centres, goal):
    """:func:`_polyline`'s points, only the ends and the turns (:func:`_corners`)."""
    pts = _polyline(start, centres, goal)
    return pts if pts.shape[0] <= 2 else pts[_corners(pts)]


def _first_bad_move(cells: CellPath, centres, checker):
    """(cell, direction) of the first move whose segment fails the exact check.

    Straight runs (consecutive moves in one direction) are checked as one segment, all
    in one batch (:func:`~potplan.globalmap.grown.first_blocked`); only the first
    failing run is checked move by move.
    """
    if len(cells) < 2:
        return None
    dirs = cells.moves[1:]
    turns = np.flatnonzero(dirs[1:] != dirs[:-1]) + 1
    starts = np.concatenate(([0], turns))  # the first move of each run
    ends = np.concatenate((turns, [len(dirs)]))
    pts = np.asarray(centres, dtype=float)  # (n, d): the cells' centres
    run = first_blocked(checker, pts[starts], pts[ends])  # moves a..b-1: cells a -> b
    if run < 0:
        return None
    a, b = int(starts[run]), int(ends[run])
    k = first_blocked(checker, pts[a:b], pts[a + 1:b + 1])
    k = a if k < 0 else a + k  # the run fails only as a whole: be safe
    return int(cells.cells[k]), int(cells.moves[k + 1])
