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
from functools import cache

import numpy as np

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
        _bases(nb.offsets)


def shortest_moves(delta, vectors) -> list[np.ndarray]:
    """The moves of least total length, each a multiple of one of ``vectors``, whose sum
    is ``delta``: at most ``dim`` nonzero displacements (an optimal basic solution of
    ``min sum c_i |v_i|, sum c_i v_i = delta, c >= 0``)."""
    d = np.asarray(delta, dtype=float)
    if not np.any(d):
        return []
    key = vectors if isinstance(vectors, tuple) else tuple(tuple(int(x) for x in v)
                                                           for v in vectors)
    inv, rows, lengths = _bases(key)
    coeffs = np.matmul(d, inv)  # delta = coeffs @ rows, per basis
    cost = (coeffs * lengths).sum(axis=1)
    cost[coeffs.min(axis=1) < -_EPS] = np.inf
    k = int(np.argmin(cost))
    return [c * v for c, v in zip(coeffs[k], rows[k]) if c > _EPS]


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


def any_near(obstacles, paths, reach: float) -> bool:
    """Whether any obstacle (point set) has a bounding box within ``reach`` (the robot's
    farthest point from its reference) of the bounding box of ``paths``: when none has,
    no obstacle can touch the robot on them."""
    if not len(obstacles):
        return False
    pts = np.vstack([np.asarray(path) for path in paths])
    lo, hi = pts.min(axis=0) - reach, pts.max(axis=0) + reach
    verts, owner = ragged(obstacles)
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    omin = np.minimum.reduceat(verts, starts, axis=0)
    omax = np.maximum.reduceat(verts, starts, axis=0)
    return bool(np.any(np.all(omax >= lo, axis=1) & np.all(omin <= hi, axis=1)))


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
