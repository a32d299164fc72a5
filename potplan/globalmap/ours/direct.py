"""The direct connection (our extension; not in Gupta & Jaiswal 2013): before the map
is built, try the path A* on the grid would at best return, the shortest path of the
neighbour set's moves from the start to the goal in free space.

The paper always builds its map (grow, hull, fill: 6.2.2.1-6.2.2.4) and waves it
before searching.  When the goal is in reach of a few straight moves, that is a fixed
cost the problem does not call for: an empty room's solve waved some 33,000 cells to
find a path of two segments.  So :class:`potplan.planner.PotentialAStar` with
``direct=True`` (the default of ``potplan``; ``potplan-paper`` keeps the paper's order)
first asks for the least-length combination of the neighbour set's moves that takes the
start to the goal, a linear programme whose optimum uses at most ``dim`` move
directions (:func:`shortest_moves`; in 2D with 8 moves the octile path: diagonal,
then straight), and certifies each of its orderings as straight segments with the exact
checker of the grown obstacles (the one that certifies every grid path). The first
ordering that passes is the answer; none passing, the paper's pipeline runs as before.

The answer's length is the neighbour set's distance between the start and the goal
themselves, which no path of grid moves beats; a grid path joins the start and goal to
cell centres first, so the two lengths agree to within the grid's rounding.
"""

from __future__ import annotations

import itertools
import math
from functools import cache

import numba
import numpy as np

from ..grown import modify_obstacles
from ..ragged import ragged

#: tolerance on a move's coefficient (in the moves' own units)
_EPS = 1e-12


@cache
def _bases(vectors: tuple[tuple[int, ...], ...]):
    """Every set of ``dim`` linearly independent move vectors: their inverse matrices
    (k, dim, dim), the vectors (k, dim, dim, rows are the moves) and their lengths."""
    dim = len(vectors[0])
    units = {}
    for v in vectors:  # one vector per direction (the shortest, its length the cost)
        a = np.asarray(v, dtype=float)
        key = tuple(np.round(a / np.linalg.norm(a), 12))
        if key not in units or np.linalg.norm(a) < np.linalg.norm(units[key]):
            units[key] = a
    vs = np.array(list(units.values()))
    combos = np.array(list(itertools.combinations(range(len(vs)), dim)), dtype=np.int64)
    rows = vs[combos]  # (k, dim, dim): each basis's moves as rows
    rows = rows[np.abs(np.linalg.det(rows)) > 1e-9]
    return np.linalg.inv(rows), rows, np.linalg.norm(rows, axis=2)


def warm_bases(neighbourhoods) -> None:
    """Compute the bases of these neighbour sets now (a process that forks runs does it
    once, so that no run pays for it)."""
    for nb in neighbourhoods:
        inv, rows, lengths = _bases(nb.offsets)
        _best_moves(np.ones(inv.shape[1]), inv, rows, lengths)  # compiled (or loaded) now


@numba.njit(cache=True)
def _best_moves(d, inv, rows, lengths):
    """The nonzero moves ``c_i v_i`` (rows) of the basis of least cost ``sum c_i |v_i|``
    among those whose coefficients ``c = d @ inv[k]`` are all >= -_EPS (the first on
    ties); no rows when ``d`` is zero."""
    dim = d.shape[0]
    best, arg = np.inf, -1
    coeffs = np.empty(dim)
    for k in range(inv.shape[0]):
        cost = 0.0
        for i in range(dim):
            c = 0.0
            for j in range(dim):
                c += d[j] * inv[k, j, i]
            if c < -_EPS:
                cost = np.inf
                break
            cost += c * lengths[k, i]
        if cost < best:
            best, arg = cost, k
    out = np.zeros((0, dim))
    if arg < 0 or not np.any(d != 0.0):
        return out
    for i in range(dim):
        coeffs[i] = 0.0
        for j in range(dim):
            coeffs[i] += d[j] * inv[arg, j, i]
    keep = coeffs > _EPS
    out = np.empty((int(keep.sum()), dim))
    m = 0
    for i in range(dim):
        if keep[i]:
            out[m] = coeffs[i] * rows[arg, i]
            m += 1
    return out


def shortest_moves(delta, vectors) -> list[np.ndarray]:
    """The moves of least total length, each a multiple of one of ``vectors``, whose sum
    is ``delta``: at most ``dim`` nonzero displacements (an optimal basic solution of
    ``min sum c_i |v_i|, sum c_i v_i = delta, c >= 0``)."""
    key = vectors if isinstance(vectors, tuple) else tuple(tuple(int(x) for x in v)
                                                           for v in vectors)
    inv, rows, lengths = _bases(key)
    return list(_best_moves(np.asarray(delta, dtype=float), inv, rows, lengths))


def candidate_paths(start, goal, vectors) -> list[list[np.ndarray]]:
    """The polylines to try, in order: :func:`shortest_moves` in each of their orders
    (``vectors`` None: the straight segment); one polyline ``[start, start]`` when the
    start is the goal."""
    a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    moves = shortest_moves(b - a, vectors) if vectors is not None else \
        ([b - a] if np.any(b - a) else [])
    if not moves:
        return [[a, a]]
    paths = []
    for order in itertools.permutations(range(len(moves))):
        points = [a]
        for i in order:
            points.append(points[-1] + moves[i])
        points[-1] = b  # exactly the goal, not a rounding of it
        paths.append(points)
    return paths


def grown_near(geometry, paths):
    """:func:`~potplan.globalmap.grown.modify_obstacles` of a point-set map when the robot
    can touch one of its obstacles on ``paths`` (:func:`near_obstacles`, the robot's
    reach its farthest point from its reference), else None; in 2D the obstacles are made
    one array once, for both."""
    reach = max(math.hypot(*p) for p in geometry.robot)
    arrays = ragged(geometry.obstacles) if geometry.dim == 2 and geometry.obstacles else None
    if len(near_obstacles(geometry.obstacles, paths, reach, arrays)) == 0:
        return None
    return modify_obstacles(geometry, arrays)


def near_obstacles(obstacles, paths, reach: float, arrays=None) -> np.ndarray:
    """Indices of the obstacles (point sets) that the robot can touch on ``paths``: those
    whose bounding box, widened by ``reach`` (the robot's farthest point from its
    reference), a segment of the paths crosses.  The widened box holds every point within
    ``reach`` of the obstacle, so an obstacle left out stays farther than ``reach`` from
    every reference point on the paths (a slab test per segment and box, with a margin
    of 1e-9 of the coordinates' scale against rounding).  ``arrays``: the obstacles'
    :func:`~potplan.globalmap.ragged.ragged` form, when the caller has it."""
    if not len(obstacles):
        return np.zeros(0, dtype=np.int64)
    verts, owner = ragged(obstacles) if arrays is None else arrays
    starts = np.searchsorted(owner, np.arange(len(obstacles) + 1))
    pts = [np.asarray(path, dtype=float) for path in paths]
    a = np.concatenate([p[:-1] for p in pts])
    b = np.concatenate([p[1:] for p in pts])
    near = np.empty(len(obstacles), dtype=np.bool_)
    _near_boxes(verts, starts, a, b, reach, near, np.empty((2, verts.shape[1])))
    return np.flatnonzero(near)


@numba.njit(cache=True, inline="always")
def _largest_abs(x, m):
    """The largest of ``m`` and every ``|x|`` (NaN once any is NaN, as ``np.abs(x).max()``)."""
    for v in x.flat:
        av = abs(v)
        if av != av or m != m:
            m = np.nan
        elif av > m:
            m = av
    return m


@numba.njit(cache=True, _nrt=False)
def _near_boxes(verts, starts, a, b, reach, near, box):
    """``near[k]``: a segment ``a[s] -> b[s]`` crosses the bounding box of the points
    ``verts[starts[k]:starts[k + 1]]`` widened by the margin, ``reach`` plus 1e-9 of the
    coordinates' scale (Liang-Barsky slabs: per axis the segment's parameter interval
    inside the slab, the whole line or none on an axis it does not move along; they must
    overlap within [0, 1]).  ``box``: (2, dim) room for a box."""
    margin = reach + 1e-9 * (1.0 + _largest_abs(b, _largest_abs(a, _largest_abs(verts, 0.0))))
    dim = verts.shape[1]
    lo, hi = box[0], box[1]
    for k in range(starts.shape[0] - 1):
        for j in range(dim):
            lo[j], hi[j] = np.inf, -np.inf
        for v in range(starts[k], starts[k + 1]):
            for j in range(dim):
                lo[j] = min(lo[j], verts[v, j])
                hi[j] = max(hi[j], verts[v, j])
        near[k] = False
        for s in range(a.shape[0]):
            first, last = 0.0, 1.0
            for j in range(dim):
                omin, omax = lo[j] - margin, hi[j] + margin
                d = b[s, j] - a[s, j]
                if d != 0:
                    t0, t1 = (omin - a[s, j]) / d, (omax - a[s, j]) / d
                    first = max(first, min(t0, t1))
                    last = min(last, max(t0, t1))
                elif a[s, j] < omin or a[s, j] > omax:  # parallel to the slab, outside
                    first, last = 1.0, 0.0
            if first <= last:
                near[k] = True
                break


class BoxChecker:
    """The exact checker of a map with no obstacle near the paths (:func:`near_obstacles`
    finds none): a segment is free when it stays in the workspace box, i.e. both its ends
    are in it (the box is convex; boundaries are free, as for
    :class:`potplan.globalmap.grown.GeometryChecker`, with the same 1e-12 slack)."""

    def __init__(self, lo, hi):
        self.lo = tuple(float(x) - 1e-12 for x in lo)
        self.hi = tuple(float(x) + 1e-12 for x in hi)
        self.segment_checks = 0

    def _inside(self, q) -> bool:
        return all(lo <= x <= hi for lo, x, hi in zip(self.lo, q, self.hi))

    def state_free(self, q) -> bool:
        return self.segment_free(q, q)  # counted as a segment check, as the exact checker does

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        return self._inside(a) and self._inside(b)


def first_free(checker, paths) -> list[tuple] | None:
    """The first of ``paths`` whose segments all pass ``checker.segment_free`` (a
    one-point path: its state passes ``state_free``), as tuples; None if none does."""
    for points in paths:
        ok = (checker.state_free(points[0]) if len(points) == 2 and
              np.array_equal(points[0], points[1]) else
              all(checker.segment_free(p, q) for p, q in zip(points, points[1:])))
        if ok:
            return [tuple(float(x) for x in p) for p in points]
    return None


def direct_path(checker, start, goal, vectors) -> list[tuple] | None:
    """The start, the corners and the goal of the first of :func:`candidate_paths` that
    ``checker`` passes; None if none does.  ``vectors`` None: the straight segment."""
    return first_free(checker, candidate_paths(start, goal, vectors))
