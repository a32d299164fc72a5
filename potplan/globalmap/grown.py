"""Steps 2 and 3 of the paper's planner: grown obstacles and their convex hulls (Gupta &
Jaiswal 2013, 6.2.2.2-6.2.2.3), and the exact tests against them.

:func:`modify_obstacles` grows every obstacle by the reflected robot (the Minkowski sum
``O (+) (-R)``, the positions of the robot's reference point at which the robot overlaps
the obstacle), piece by convex piece; :func:`obstacle_regions` takes the convex hull of
each grown obstacle (the paper's step) or keeps the exact pieces.  In 2D the whole map is
grown in a few calls (the pairwise vertex sums and their hulls in one compiled pass, a
non-convex obstacle's triangles in one GEOS call, see :mod:`potplan.globalmap.ragged`):
the result is a :class:`GrownObstacles` of ragged arrays,
with a per-obstacle view for the code that wants lists.  In 3D every obstacle is a convex
point set whose sum is one qhull call.

:class:`GeometryChecker` tests states and segments exactly against the grown pieces
(Cyrus-Beck clipping against their half-spaces).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numba
import numpy as np

from .geometry import box_bounds, box_bounds_many, convex_pieces, hull_3d, reflect
from .ragged import convex_hulls_2d, halfspaces_2d, minkowski_sums_2d, ragged, split, triangles_2d

HULLS = ("convex", "exact")


class GrownObstacles(Sequence):
    """The grown obstacles of a map: convex pieces as ragged arrays.

    vertices : (N, d) vertices of every piece (2D: counter-clockwise hull vertices)
    piece : (N,) the piece each vertex belongs to (sorted)
    obstacle : (P,) the obstacle each piece grew from

    As a sequence it is, per obstacle, the list of its pieces' vertex arrays.
    """

    def __init__(self, vertices: np.ndarray, piece: np.ndarray, obstacle: np.ndarray,
                 count: int, planes=None):
        self.vertices, self.piece, self.obstacle, self.count = vertices, piece, obstacle, count
        #: 3D: the pieces' facets (normals, offsets, owner piece), known from the growth
        self.planes = planes
        self._pieces: list[np.ndarray] | None = None

    def pieces(self) -> list[np.ndarray]:
        """Every piece's vertices, in piece order."""
        if self._pieces is None:
            self._pieces = split(self.vertices, self.piece, len(self.obstacle))
        return self._pieces

    def __len__(self) -> int:
        return self.count

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self.count))]
        if not -self.count <= i < self.count:
            raise IndexError(i)
        pieces = self.pieces()
        return [pieces[k] for k in np.flatnonzero(self.obstacle == i % self.count)]


def convex_mask(vertices: np.ndarray, owner: np.ndarray, count: int,
                tol: float = 1e-12) -> np.ndarray:
    """Which of ``count`` simple polygons (ragged, not closed, ``owner`` sorted) turn one
    way only: every cross product of consecutive edges is at least ``-tol``, or every one
    at most ``tol``."""
    out = np.zeros(count, dtype=np.bool_)
    if count:
        _turn_one_way(np.ascontiguousarray(vertices, dtype=float),
                      np.ascontiguousarray(owner, dtype=np.int64), tol, out)
    return out


@numba.njit(cache=True, _nrt=False)
def _turn_one_way(vertices, owner, tol, out):
    """:func:`convex_mask` into ``out``: per run of ``owner``, the least and the largest
    cross product ``e_k x e_{k+1}`` of the edges ``e_k = v_{k+1} - v_k`` (cyclic)."""
    n = vertices.shape[0]
    first = 0
    while first < n:
        last = first
        while last + 1 < n and owner[last + 1] == owner[first]:
            last += 1
        lo, hi = np.inf, -np.inf
        for k in range(first, last + 1):
            k1 = k + 1 if k < last else first
            k2 = k1 + 1 if k1 < last else first
            ex, ey = vertices[k1, 0] - vertices[k, 0], vertices[k1, 1] - vertices[k, 1]
            fx, fy = vertices[k2, 0] - vertices[k1, 0], vertices[k2, 1] - vertices[k1, 1]
            cross = ex * fy - ey * fx
            lo, hi = min(lo, cross), max(hi, cross)
        out[owner[first]] = lo >= -tol or hi <= tol
        first = last + 1


def _key(polygon) -> tuple:
    return tuple(map(tuple, np.asarray(polygon, dtype=float).tolist()))


@functools.lru_cache(maxsize=64)
def _reflected_pieces(robot: tuple) -> tuple:
    """The convex pieces of ``-R`` (a robot's polygon as a tuple of vertices): the same
    for every solve of a problem, so computed once (read-only arrays)."""
    pieces = [reflect(p) for p in convex_pieces(np.asarray(robot, dtype=float))]
    for p in pieces:
        p.setflags(write=False)
    return tuple(pieces)


def modify_obstacles(geometry, arrays=None) -> GrownObstacles:
    """Grow every obstacle by the robot's shape (paper 6.2.2.2).

    Per obstacle, the convex pieces of ``O (+) (-R)``: the Minkowski sums of each convex
    piece of the obstacle with each convex piece of the reflected robot.  Their union is
    exactly the set of reference-point positions where the robot overlaps the obstacle.
    Convex obstacles (all of a grid's rectangles) are their own single piece; the
    non-convex ones are split into their constrained Delaunay triangles
    (:func:`potplan.globalmap.ragged.triangles_2d`, one GEOS call for all of them; the robot, a
    single polygon, by :func:`potplan.globalmap.geometry.convex_pieces`).  ``arrays``:
    the 2D obstacles' :func:`~potplan.globalmap.ragged.ragged` form, when the caller has
    it.
    """
    if geometry.dim == 3:
        return _grow_3d(geometry)
    n = len(geometry.obstacles)
    if n == 0:
        return GrownObstacles(np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64), 0)
    robot_pieces = list(_reflected_pieces(_key(geometry.robot)))
    verts, owner = ragged(geometry.obstacles) if arrays is None else arrays
    convex = convex_mask(verts, owner, n)
    if convex.all():  # each obstacle is its own piece (all of a grid's rectangles)
        sv, so = minkowski_sums_2d(verts, owner, n, robot_pieces)
        return GrownObstacles(sv, so, np.repeat(np.arange(n), len(robot_pieces)), n)
    keep = convex[owner]
    kept = np.flatnonzero(convex)
    rank = np.cumsum(convex) - 1  # piece index of each convex obstacle
    concave = np.flatnonzero(~convex)
    # the non-convex obstacles: their triangles, all in one call
    cmask = ~keep
    cidx = np.searchsorted(concave, owner[cmask])
    tv, tt, tp = triangles_2d(verts[cmask], cidx, len(concave))
    pv = np.concatenate([verts[keep], tv])
    po = np.concatenate([rank[owner[keep]], tt + len(kept)])
    piece_obstacle = np.concatenate([kept, concave[tp]]).astype(np.int64)
    sv, so = minkowski_sums_2d(pv, po, len(piece_obstacle), robot_pieces)
    return GrownObstacles(sv, so, np.repeat(piece_obstacle, len(robot_pieces)), n)


def _grow_3d(geometry) -> GrownObstacles:
    """Each convex obstacle plus the reflected robot.  Two axis-aligned boxes (the usual
    3D obstacle and robot) sum to a box, computed for all of them at once with its six
    facets; any other pair is one qhull call on the pairwise vertex sums."""
    robot = reflect(hull_3d(geometry.robot)[0])
    rbox = box_bounds(robot)
    count = len(geometry.obstacles)
    if not count:
        return GrownObstacles(np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros(0, np.int64), 0)
    is_box, lo, hi = box_bounds_many(geometry.obstacles)
    if rbox is None:
        is_box[:] = False
    else:
        lo, hi = lo + rbox[0], hi + rbox[1]
    pieces, normals, offsets = [None] * count, [None] * count, [None] * count
    corner = (np.arange(8)[:, None] >> np.array([2, 1, 0])) & 1  # x outer, z inner
    boxes = np.flatnonzero(is_box)
    verts = np.where(corner[None].astype(bool), hi[boxes, None, :], lo[boxes, None, :])
    box_normals = np.vstack([-np.eye(3), np.eye(3)])
    box_offsets = np.concatenate([-lo, hi], axis=1)
    for k, i in enumerate(boxes.tolist()):
        pieces[i], normals[i], offsets[i] = verts[k], box_normals, box_offsets[i]
    for i in np.flatnonzero(~is_box):  # a qhull call per other convex obstacle
        o = hull_3d(geometry.obstacles[i])[0]
        pieces[i], _, (normals[i], offsets[i]) = hull_3d(
            (o[:, None, :] + robot[None, :, :]).reshape(-1, 3))
    owner = np.repeat(np.arange(count), [len(d) for d in offsets])
    verts, own = ragged(pieces)
    planes = (np.vstack(normals), np.concatenate(offsets), owner)
    return GrownObstacles(verts, own, np.arange(count), count, planes)


def obstacle_regions(grown: GrownObstacles, hull: str = "convex") -> list[np.ndarray]:
    """The regions to fill: the convex hull of each grown obstacle (paper 6.2.2.3), or
    with ``hull="exact"`` the grown obstacle's convex pieces themselves."""
    if hull not in HULLS:
        raise ValueError(f"hull must be one of {HULLS}, got {hull!r}")
    if hull == "exact" or len(grown.obstacle) == grown.count:  # one piece each: its hull
        return list(grown.pieces())
    if grown.vertices.shape[1] == 3:
        return [hull_3d(np.vstack(ps))[0] for ps in grown]
    v, starts = obstacle_regions_ragged(grown, hull)
    return np.split(v, starts[1:-1]) if grown.count else []


def obstacle_regions_ragged(grown: GrownObstacles, hull: str = "convex"):
    """2D: :func:`obstacle_regions` as one (N, 2) array of the regions' vertices and
    the (count + 1,) index of each region's first (no list of arrays: the fill takes
    them as they are)."""
    if hull not in HULLS:
        raise ValueError(f"hull must be one of {HULLS}, got {hull!r}")
    if hull == "exact" or len(grown.obstacle) == grown.count:
        v, o, count = grown.vertices, grown.piece, len(grown.obstacle)
    else:
        owner = grown.obstacle[grown.piece]
        order = np.argsort(owner, kind="stable")
        count = grown.count
        v, o = convex_hulls_2d(grown.vertices[order], owner[order], count)
    return v, np.searchsorted(o, np.arange(count + 1)).astype(np.int64)


class GeometryChecker:
    """Exact state and segment tests against convex C-space pieces (Cyrus-Beck clipping).

    ``pieces`` is a :class:`GrownObstacles` or a list of convex point sets.  A segment
    collides when it enters a piece's interior by more than ``tol``; touching a boundary
    is free.  Segments must also stay in the workspace box.
    """

    def __init__(self, pieces, lo, hi, tol: float = 1e-9):
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.tol = tol
        dim = len(self.lo)
        self.normals, self.offsets, self.owner = _halfspaces(pieces, dim)
        self.normals = np.ascontiguousarray(self.normals, dtype=float)
        self.count = int(self.owner.max()) + 1 if len(self.owner) else 0
        # owner is sorted: the rows of piece k are starts[k]:starts[k + 1]
        self.starts = np.searchsorted(self.owner, np.arange(self.count + 1)).astype(np.int64)
        self.segment_checks = 0

    def in_bounds(self, q) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lo - 1e-12) and np.all(q <= self.hi + 1e-12))

    def state_free(self, q) -> bool:
        return self.segment_free(q, q)

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        return _segment_free(self.normals, self.offsets, self.starts, self.lo, self.hi,
                             np.asarray(a, dtype=float), np.asarray(b, dtype=float), self.tol)

    def states_free(self, points) -> np.ndarray:
        """:meth:`state_free` for every row of ``points`` (n, dim), in one compiled call."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, len(self.lo)))
        return _states_free(self.normals, self.offsets, self.starts, self.lo, self.hi, pts,
                            self.tol)

    def first_blocked(self, a, b) -> int:
        """The first ``k`` whose segment ``a[k] -> b[k]`` is not free (-1: all are free),
        in one compiled call; counted as the segment checks made one by one up to it."""
        a, b = (np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, len(self.lo)))
                for x in (a, b))
        k = _first_blocked(self.normals, self.offsets, self.starts, self.lo, self.hi, a, b,
                           self.tol)
        self.segment_checks += len(a) if k < 0 else k + 1
        return k


def first_blocked(checker, a, b) -> int:
    """The first ``k`` whose segment ``a[k] -> b[k]`` fails ``checker`` (-1: none): its
    ``first_blocked`` batch when it has one, else ``segment_free`` one by one."""
    batch = getattr(checker, "first_blocked", None)
    if batch is not None:
        return int(batch(a, b))
    for k in range(len(a)):
        if not checker.segment_free(a[k], b[k]):
            return k
    return -1


@numba.njit(cache=True)
def _first_blocked(normals, offsets, starts, lo, hi, a, b, tol):
    for k in range(a.shape[0]):
        if not _segment_free(normals, offsets, starts, lo, hi, a[k], b[k], tol):
            return k
    return -1


@numba.njit(cache=True)
def _states_free(normals, offsets, starts, lo, hi, points, tol):
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = _segment_free(normals, offsets, starts, lo, hi, points[i], points[i], tol)
    return out


@numba.njit(cache=True)
def _segment_free(normals, offsets, starts, lo, hi, a, b, tol):
    """Cyrus-Beck: the segment stays in the box and enters no piece's interior deeper
    than ``tol`` (the pieces' half-spaces are rows ``starts[k]:starts[k+1]``)."""
    dim = a.shape[0]
    for k in range(dim):
        if min(a[k], b[k]) < lo[k] - 1e-12 or max(a[k], b[k]) > hi[k] + 1e-12:
            return False
    for p in range(starts.shape[0] - 1):
        t0, t1 = 0.0, 1.0
        for r in range(starts[p], starts[p + 1]):
            num = -offsets[r] + tol  # n.(a + t(b - a)) - d + tol <= 0 inside
            den = 0.0
            for k in range(dim):
                num += normals[r, k] * a[k]
                den += normals[r, k] * (b[k] - a[k])
            if abs(den) < 1e-15:
                if num > 0:
                    t0, t1 = 1.0, 0.0  # parallel and outside: misses this piece
                    break
                continue
            t = -num / den
            if den < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 >= t1:
                break
        if t0 < t1:
            return False
    return True


def _halfspaces(pieces, dim: int):
    """Normals, offsets and owner piece of every face of every piece
    (``piece = {x : n.x <= d}``)."""
    if isinstance(pieces, GrownObstacles) and dim == 2:
        return halfspaces_2d(pieces.vertices, pieces.piece)
    if isinstance(pieces, GrownObstacles) and pieces.planes is not None:
        return pieces.planes
    pieces = list(pieces.pieces() if isinstance(pieces, GrownObstacles) else pieces)
    if not pieces:
        return np.zeros((0, dim)), np.zeros(0), np.zeros(0, dtype=np.int64)
    if dim == 2:
        v, o = ragged(pieces)
        return halfspaces_2d(*convex_hulls_2d(v, o, len(pieces)))
    normals, offsets, owner = [], [], []
    for k, p in enumerate(pieces):
        n, d = hull_3d(p)[2]
        normals.append(n)
        offsets.append(d)
        owner.append(np.full(len(d), k))
    return np.vstack(normals), np.concatenate(offsets), np.concatenate(owner)
