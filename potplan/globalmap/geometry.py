"""Geometry for the paper's obstacle modification: convex hulls, Minkowski sums, pieces.

Gupta & Jaiswal (2013) grow every obstacle by the robot's shape (paper 6.2.2.2) and
then take the convex hull of each grown obstacle (paper 6.2.2.3).  This module holds
those two steps for 2D and 3D point sets, plus the convex decomposition of a simple
polygon that the exact (non-hull) option and the collision world both need.

Hulls come from qhull in 3D (``scipy.spatial``); :func:`convex_hull_2d` is a monotone
chain for one small point set.  The batch versions for many 2D point sets at once (one
sort and one compiled pass; Minkowski sums, half-spaces, triangulation) are in
:mod:`potplan.globalmap.ragged`, so the planner's hot path has no per-obstacle Python loop.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

__all__ = [
    "convex_hull_2d",
    "convex_hull_3d",
    "hull_3d",
    "box_bounds",
    "convex_pieces",
    "is_convex",
    "minimum_width_2d",
    "minkowski_sum_convex",
    "reflect",
]


def convex_hull_2d(points) -> np.ndarray:
    """Convex hull of 2D points, counter-clockwise, no repeated or collinear vertices.

    Andrew's monotone chain.  The hull is the set C of the paper's Fig. 2 (all convex
    combinations of the points, paper 6.2.2.3); its vertices are a subset of the points.

    Parameters
    ----------
    points : array_like, shape (n, 2)

    Returns
    -------
    ndarray, shape (m, 2)
        Hull vertices in counter-clockwise order starting from the lowest-x point.
        Fewer than 3 rows when the points are collinear or coincide.

    Examples
    --------
    >>> convex_hull_2d([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2]]).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    """
    # on Python floats: for the few points of a swept robot piece or a grown obstacle
    # (the certifier builds one hull per checked segment) this beats any array call
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float).reshape(-1, 2).tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def half(seq) -> list:
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) -
                                     (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    return np.array(half(pts)[:-1] + half(reversed(pts))[:-1])


def convex_hull_3d(points) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of 3D points as vertices and outward-facing triangles (paper 6.2.2.3).

    Computed by qhull (``scipy.spatial.ConvexHull``, Barber, Dobkin & Huhdanpaa 1996),
    its triangles oriented counter-clockwise seen from outside.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        At least four points that are not coplanar.

    Returns
    -------
    vertices : ndarray, shape (m, 3)
        The hull's vertices (a subset of the points).
    faces : ndarray of int, shape (k, 3)
        Triangles indexing ``vertices``, counter-clockwise seen from outside.

    Raises
    ------
    ValueError
        If the points are coplanar (the hull has no volume).

    Examples
    --------
    >>> cube = [[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    >>> v, f = convex_hull_3d(cube + [[0.5, 0.5, 0.5]])
    >>> len(v), len(f)
    (8, 12)
    """
    v, f, _ = hull_3d(points)
    return v, f


def hull_3d(points) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """:func:`convex_hull_3d` plus the hull's facets as half-spaces ``n.x <= d``
    (unit outward normals, one per facet: qhull merges coplanar triangles' planes)."""
    from scipy.spatial import ConvexHull, QhullError  # 3D only: not on every import

    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) < 4:
        raise ValueError("a 3D hull needs at least 4 points that are not coplanar")
    try:
        hull = ConvexHull(pts)
    except QhullError as e:
        raise ValueError(f"the points are coplanar, collinear or coincide ({e.__class__.__name__})"
                         ) from None
    faces = hull.simplices.copy()
    a, b, c = pts[faces[:, 0]], pts[faces[:, 1]], pts[faces[:, 2]]
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), hull.equations[:, :3]) < 0
    faces[inward] = faces[inward][:, [0, 2, 1]]
    used = np.unique(faces)
    remap = np.full(len(pts), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    planes = np.unique(np.round(hull.equations, 12), axis=0)
    return pts[used], remap[faces], (planes[:, :3], -planes[:, 3])


def box_bounds(points, tol: float = 1e-12):
    """``(lo, hi)`` when the points are exactly the corners of an axis-aligned box (every
    coordinate at its axis's minimum or maximum, every corner present), else None.

    >>> box_bounds([[x, y, z] for x in (0, 2) for y in (0, 1) for z in (0, 3)])
    ([0.0, 0.0, 0.0], [2.0, 1.0, 3.0])
    >>> box_bounds([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]) is None
    True
    """
    p = np.asarray(points, dtype=float)
    lo, hi = p.min(axis=0), p.max(axis=0)
    at_lo, at_hi = np.abs(p - lo) <= tol, np.abs(p - hi) <= tol
    if not np.all(at_lo | at_hi) or np.any(hi - lo <= tol):
        return None
    corners = {tuple(row) for row in at_hi.astype(int).tolist()}
    if len(corners) != 2 ** p.shape[1]:
        return None
    return lo.tolist(), hi.tolist()


def box_bounds_many(point_sets, tol: float = 1e-12):
    """:func:`box_bounds` of many point sets at once: ``(is_box, lo, hi)``, a mask and
    the ``(m, d)`` corners (NaN where no box).  Sets of exactly ``2**d`` points are
    tested together; any other set by :func:`box_bounds` itself.

    >>> ok, lo, hi = box_bounds_many([[[x, y] for x in (0, 2) for y in (1, 3)],
    ...                               [[0, 0], [1, 0], [0, 1]]])
    >>> ok.tolist(), lo[0].tolist(), hi[0].tolist()
    ([True, False], [0.0, 1.0], [2.0, 3.0])
    """
    sets = [np.asarray(q, dtype=float) for q in point_sets]
    d = sets[0].shape[1] if sets else 2
    lo, hi = np.full((len(sets), d), np.nan), np.full((len(sets), d), np.nan)
    ok = np.zeros(len(sets), dtype=bool)
    even = np.array([len(q) == 2 ** d and q.shape[1] == d for q in sets], dtype=bool)
    for i in np.flatnonzero(~even):  # any other count: one at a time
        b = box_bounds(sets[i], tol)
        if b is not None:
            ok[i], lo[i], hi[i] = True, b[0], b[1]
    idx = np.flatnonzero(even)
    if len(idx):
        p = np.stack([sets[i] for i in idx])  # (k, 2**d, d)
        a, b = p.min(axis=1), p.max(axis=1)
        at_lo, at_hi = np.abs(p - a[:, None]) <= tol, np.abs(p - b[:, None]) <= tol
        code = (at_hi * (1 << np.arange(d))).sum(axis=2)  # the corner each point is
        every = (np.sort(code, axis=1) == np.arange(2 ** d)).all(axis=1)
        box = (at_lo | at_hi).all(axis=(1, 2)) & (b - a > tol).all(axis=1) & every
        ok[idx[box]], lo[idx[box]], hi[idx[box]] = True, a[box], b[box]
    return ok, lo, hi


def reflect(points) -> np.ndarray:
    """The robot reflected through its reference point, ``-R`` (paper 6.2.2.2).

    Examples
    --------
    >>> reflect([[1, 0], [0, 2]]).tolist()
    [[-1.0, -0.0], [-0.0, -2.0]]
    """
    return -np.asarray(points, dtype=float)


def minkowski_sum_convex(a, b) -> np.ndarray:
    """Minkowski sum of two convex point sets, as the hull of all pairwise sums.

    The grown obstacle of paper 6.2.2.2 is ``O (+) (-R)``: every position of the
    robot's reference point at which the robot overlaps the obstacle.  For convex
    ``O`` and ``R`` it is the convex hull of ``{o - r}``.

    Parameters
    ----------
    a, b : array_like, shape (n, d) and (m, d), d in {2, 3}

    Returns
    -------
    ndarray
        2D: hull vertices counter-clockwise.  3D: hull vertices (faces via
        :func:`convex_hull_3d`).

    Examples
    --------
    >>> sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> minkowski_sum_convex(sq, reflect([[0, 0], [1, 0], [0, 1]])).shape
    (5, 2)
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    sums = (a[:, None, :] + b[None, :, :]).reshape(-1, a.shape[1])
    if a.shape[1] == 2:
        return convex_hull_2d(sums)
    return convex_hull_3d(sums)[0]


def is_convex(vertices, tol: float = 1e-12) -> bool:
    """True when the simple polygon's vertices turn one way only.

    Examples
    --------
    >>> is_convex([[0, 0], [1, 0], [1, 1], [0, 1]]), is_convex([[0, 0], [2, 0], [1, 0.5], [1, 2]])
    (True, False)
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) > 64:
        d1 = np.roll(v, -1, axis=0) - v
        d2 = np.roll(v, -2, axis=0) - np.roll(v, -1, axis=0)
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        return bool(np.all(cross >= -tol) or np.all(cross <= tol))
    # a robot's or an obstacle's few vertices: the same products on Python floats
    pts = v.tolist()
    n = len(pts)
    lo, hi = math.inf, -math.inf
    for k in range(n):
        (ax, ay), (bx, by), (cx, cy) = pts[k], pts[(k + 1) % n], pts[(k + 2) % n]
        cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
        if cross != cross:  # NaN: no way, as the array form's comparisons
            return False
        lo, hi = min(lo, cross), max(hi, cross)
    return n == 0 or lo >= -tol or hi <= tol


def _open_ring(vertices: np.ndarray) -> np.ndarray:
    """The vertices without a closing repeat of the first (as a shapely ring's
    ``coords[:-1]``)."""
    if len(vertices) > 1 and np.array_equal(vertices[0], vertices[-1]):
        return vertices[:-1]
    return vertices


def convex_pieces(polygon) -> list[np.ndarray]:
    """Split a simple polygon into convex pieces that cover it exactly.

    Constrained Delaunay triangulation, then Hertel-Mehlhorn merging: two pieces that
    share an edge are merged while the union stays convex.  A convex polygon is
    returned as itself.

    Parameters
    ----------
    polygon : shapely Polygon or array_like, shape (n, 2)

    Returns
    -------
    list of ndarray
        Counter-clockwise vertex arrays of convex pieces whose union is the polygon.

    Examples
    --------
    >>> u = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
    >>> pieces = convex_pieces(u)
    >>> 3 <= len(pieces) <= 4, round(sum(Polygon(p).area for p in pieces), 9)
    (True, 7.0)
    """
    if not isinstance(polygon, Polygon):  # vertices: a convex one needs no GEOS object
        ext = _open_ring(np.asarray(polygon, dtype=float))
        if ext.ndim == 2 and ext.shape[1] == 2 and len(ext) >= 3 and is_convex(ext):
            return [convex_hull_2d(ext)]
    poly = polygon if isinstance(polygon, Polygon) else Polygon(np.asarray(polygon, float))
    ext = np.asarray(poly.exterior.coords)[:-1]
    if is_convex(ext):
        return [convex_hull_2d(ext)]
    tris = [Polygon(t) for t in shapely.constrained_delaunay_triangles(poly).geoms]
    pieces = [t for t in tris if t.area > 0]
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                if pieces[i].intersection(pieces[j]).length <= 0:
                    continue
                union = pieces[i].union(pieces[j])
                if union.geom_type != "Polygon":
                    continue
                hull = union.convex_hull
                if abs(hull.area - union.area) <= 1e-9 * max(hull.area, 1e-12):
                    pieces[i] = hull
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [convex_hull_2d(np.asarray(p.exterior.coords)[:-1]) for p in pieces]


def minimum_width_2d(vertices) -> float:
    """Minimum width of a convex polygon (rotating calipers over its hull edges).

    The smallest distance between two parallel lines enclosing the polygon: the
    thinnest the shape is in any direction.

    Examples
    --------
    >>> minimum_width_2d([[0, 0], [4, 0], [4, 1], [0, 1]])
    1.0
    """
    h = convex_hull_2d(vertices)
    if len(h) < 3:
        return 0.0
    best = np.inf
    for i in range(len(h)):
        a, b = h[i], h[(i + 1) % len(h)]
        e = b - a
        n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
        best = min(best, float(np.max(np.abs((h - a) @ n))))
    return best


def grow_polygon(obstacle, robot, exact: bool = True):
    """The C-space obstacle ``O (+) (-R)`` of a 2D obstacle for a 2D robot (6.2.2.2).

    Parameters
    ----------
    obstacle, robot : array_like, shape (n, 2)
        Simple polygons; the robot's vertices are relative to its reference point.
    exact : bool
        True: the exact Minkowski sum, the union over pairs of convex pieces.  False:
        the paper's convex hull of the grown obstacle (6.2.2.3).

    Returns
    -------
    shapely Polygon (or MultiPolygon for a non-convex robot's rare disjoint pieces)

    Examples
    --------
    >>> round(grow_polygon([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]).area, 9)
    4.0
    """
    obs = np.asarray(obstacle, dtype=float)
    rob_pieces = convex_pieces(np.asarray(robot, dtype=float))
    if not exact:
        rob = np.vstack(rob_pieces)
        return Polygon(minkowski_sum_convex(convex_hull_2d(obs), reflect(rob)))
    parts = [Polygon(minkowski_sum_convex(o, reflect(r)))
             for o in convex_pieces(obs) for r in rob_pieces]
    return shapely.union_all(parts)


def path_length(points) -> float:
    """Length of a polyline (sum of its segments' Euclidean lengths).

    >>> path_length([(0, 0), (3, 4), (3, 5)])
    6.0
    """
    p = np.asarray(points, dtype=float)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0
