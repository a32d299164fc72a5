"""Ragged sets of 2D points as (points, owner index) arrays, and the batch geometry on
them that the planner's growth step uses (paper 6.2.2.2-6.2.2.3): convex hulls of many
sets in one sort and one compiled monotone-chain pass, Minkowski sums of many convex
pieces with the robot's pieces, edge half-spaces, and constrained Delaunay triangles of
many polygons in one GEOS call.  No per-set Python loop."""

from __future__ import annotations

import numba
import numpy as np
import shapely

__all__ = ["convex_hulls_2d", "halfspaces_2d", "minkowski_sums_2d", "ragged", "split",
           "triangles_2d"]


def ragged(point_sets) -> tuple[np.ndarray, np.ndarray]:
    """A list of (n_i, d) point arrays as one (sum n_i, d) array and its owner index."""
    sets = [np.asarray(p, dtype=float) for p in point_sets]
    if not sets:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    owner = np.repeat(np.arange(len(sets)), [len(p) for p in sets])
    return np.concatenate(sets), owner


def split(points: np.ndarray, owner: np.ndarray, count: int) -> list[np.ndarray]:
    """The inverse of :func:`ragged` (``owner`` sorted)."""
    if count == 0:
        return []
    cuts = np.searchsorted(owner, np.arange(1, count))
    return np.split(points, cuts)


def convex_hulls_2d(points: np.ndarray, owner: np.ndarray, count: int):
    """Convex hulls of ``count`` 2D point sets given as (points, owner index), in one
    compiled pass (one sort, then Andrew's monotone chain per set); returns (vertices,
    owner) with each hull counter-clockwise from its lowest-x point, not closed, without
    repeated or collinear vertices.  A set whose hull has no area gives fewer than three
    vertices.

    Examples
    --------
    >>> v, o = convex_hulls_2d(np.array([[0, 0], [2, 0], [1, 1], [0, 2.0], [5, 5], [6, 5],
    ...                                  [5, 6]]), np.array([0, 0, 0, 0, 1, 1, 1]), 2)
    >>> o.tolist(), [shapely.Polygon(h).area for h in split(v, o, 2)]
    ([0, 0, 0, 1, 1, 1], [2.0, 0.5])
    """
    if count == 0 or len(points) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    pts = np.asarray(points, dtype=float)
    owner = np.asarray(owner, dtype=np.int64)
    order = np.lexsort((pts[:, 1], pts[:, 0], owner))
    pts, owner = pts[order], owner[order]
    fresh = np.r_[True, (owner[1:] != owner[:-1]) | np.any(pts[1:] != pts[:-1], axis=1)]
    pts, owner = pts[fresh], owner[fresh]
    starts = np.searchsorted(owner, np.arange(count + 1)).astype(np.int64)
    out = np.empty((2 * len(pts) + 1, 2))
    out_owner = np.empty(2 * len(pts) + 1, dtype=np.int64)
    m = _monotone_chains(pts, starts, out, out_owner)
    return out[:m], out_owner[:m]


@numba.njit(cache=True)
def _monotone_chains(pts, starts, out, out_owner):
    """Andrew's monotone chain on each sorted, duplicate-free group; returns the count."""
    m = 0
    for g in range(starts.shape[0] - 1):
        a, b = starts[g], starts[g + 1]
        base = m
        if b - a <= 2:
            for i in range(a, b):
                out[m] = pts[i]
                m += 1
        else:
            for i in range(a, b):  # lower hull
                while m >= base + 2 and _cross(out[m - 2], out[m - 1], pts[i]) <= 0:
                    m -= 1
                out[m] = pts[i]
                m += 1
            t = m + 1
            for i in range(b - 2, a - 1, -1):  # upper hull
                while m >= t and _cross(out[m - 2], out[m - 1], pts[i]) <= 0:
                    m -= 1
                out[m] = pts[i]
                m += 1
            m -= 1  # the last point is the first
        out_owner[base:m] = g
    return m


@numba.njit(cache=True)
def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def minkowski_sums_2d(points: np.ndarray, owner: np.ndarray, count: int, robot_pieces):
    """``P (+) R`` for every convex piece ``P`` (ragged) and every convex robot piece
    ``R`` (paper 6.2.2.2): all pairwise vertex sums and their hulls in one compiled pass
    (``_sum_hulls``).  Returns (vertices, owner) with owner ``i * len(robot_pieces) +
    j`` for piece ``i`` and robot piece ``j``, as :func:`convex_hulls_2d` of the sums."""
    nr = len(robot_pieces)
    if count == 0 or len(points) == 0 or nr == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    robot, robot_owner = ragged(robot_pieces)
    owner = np.asarray(owner, dtype=np.int64)
    order = np.argsort(owner, kind="stable")  # each piece's points, in their order
    pts = np.ascontiguousarray(np.asarray(points, dtype=float)[order])
    pstarts = np.searchsorted(owner[order], np.arange(count + 1))
    rstarts = np.searchsorted(robot_owner, np.arange(nr + 1))
    size = 2 * len(pts) * len(robot) + 1
    out, out_owner = np.empty((size, 2)), np.empty(size, dtype=np.int64)
    m = _sum_hulls(pts, pstarts, robot, rstarts, out, out_owner)
    return out[:m], out_owner[:m]


@numba.njit(cache=True)
def _sum_hulls(pts, pstarts, robot, rstarts, out, out_owner):
    """The hull of ``P_i (+) R_j`` for every piece ``i`` (rows ``pstarts[i]:pstarts[i+1]``
    of ``pts``) and robot piece ``j`` (of ``robot``), group ``i * nr + j``: the sums in
    the order ``a`` of ``P_i``, then ``b`` of ``R_j``, sorted by x then y (stable, as
    :func:`convex_hulls_2d`'s sort), repeated points dropped, then
    :func:`_monotone_chains`.  Returns how many hull vertices it wrote."""
    count, nr = pstarts.shape[0] - 1, rstarts.shape[0] - 1
    total = 0
    for i in range(count):
        total += (pstarts[i + 1] - pstarts[i]) * robot.shape[0]
    sums = np.empty((total, 2))
    starts = np.empty(count * nr + 1, dtype=np.int64)
    w = 0
    for i in range(count):
        for j in range(nr):
            starts[i * nr + j] = w
            g0 = w
            for a in range(pstarts[i], pstarts[i + 1]):
                for b in range(rstarts[j], rstarts[j + 1]):
                    sums[w, 0] = pts[a, 0] + robot[b, 0]
                    sums[w, 1] = pts[a, 1] + robot[b, 1]
                    w += 1
            if w - g0 > 1:
                _sort_xy(sums[g0:w])
                w = _drop_repeats(sums, g0, w)
    starts[count * nr] = w
    return _monotone_chains(sums, starts, out, out_owner)


@numba.njit(cache=True)
def _drop_repeats(rows, a, b):
    """Rows ``a:b`` (sorted) without a row equal to the one before it, moved up in
    place; returns the end of the kept rows."""
    w = a + 1
    for k in range(a + 1, b):
        if rows[k, 0] != rows[w - 1, 0] or rows[k, 1] != rows[w - 1, 1]:
            rows[w] = rows[k]
            w += 1
    return w


@numba.njit(cache=True)
def _sort_xy(rows):
    """Sort 2D points by x, then y, in place and stably (equal points keep their order,
    as ``np.lexsort``'s): an insertion sort for a few, two stable argsorts else."""
    n = rows.shape[0]
    if n > 48:
        by_y = rows[np.argsort(rows[:, 1], kind="mergesort")]
        rows[:] = by_y[np.argsort(by_y[:, 0], kind="mergesort")]
        return
    for k in range(1, n):
        x, y = rows[k, 0], rows[k, 1]
        i = k - 1
        while i >= 0 and (rows[i, 0] > x or (rows[i, 0] == x and rows[i, 1] > y)):
            rows[i + 1, 0], rows[i + 1, 1] = rows[i, 0], rows[i, 1]
            i -= 1
        rows[i + 1, 0], rows[i + 1, 1] = x, y


def halfspaces_2d(vertices: np.ndarray, owner: np.ndarray):
    """Unit outward normals ``n`` and offsets ``d`` of every edge of counter-clockwise
    convex polygons given as (vertices, owner); ``polygon = {x : n.x <= d}``.  Returns
    (normals, offsets, owner of each edge); polygons without area give no edges."""
    if len(vertices) == 0:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.int64)
    n = len(vertices)
    normals, offsets, out_owner = np.empty((n, 2)), np.empty(n), np.empty(n, dtype=np.int64)
    m = _edge_halfspaces(np.ascontiguousarray(vertices, dtype=float),
                         np.ascontiguousarray(owner, dtype=np.int64), normals, offsets,
                         out_owner)
    return normals[:m], offsets[:m], out_owner[:m]


@numba.njit(cache=True, _nrt=False)
def _edge_halfspaces(vertices, owner, normals, offsets, out_owner):
    """:func:`halfspaces_2d` in one pass into the output arrays; returns how many edges
    it wrote.  Each run of ``owner`` is a polygon, its edge ``k`` from vertex ``k`` to
    the next (the last to the first); a polygon of fewer than three vertices and an edge
    of length 0 give none."""
    n = vertices.shape[0]
    m = 0
    first = 0
    while first < n:
        last = first
        while last + 1 < n and owner[last + 1] == owner[first]:
            last += 1
        if last - first >= 2:
            for k in range(first, last + 1):
                j = k + 1 if k < last else first
                nx = vertices[j, 1] - vertices[k, 1]
                ny = -(vertices[j, 0] - vertices[k, 0])
                norm = np.sqrt(nx * nx + ny * ny)
                if norm > 0:
                    nx, ny = nx / norm, ny / norm
                    normals[m, 0], normals[m, 1] = nx, ny
                    offsets[m] = nx * vertices[k, 0] + ny * vertices[k, 1]
                    out_owner[m] = owner[k]
                    m += 1
        first = last + 1
    return m


def triangles_2d(points: np.ndarray, owner: np.ndarray, count: int):
    """Constrained Delaunay triangles of ``count`` simple polygons (ragged, not closed),
    in one vectorised GEOS call: returns (vertices, triangle index, polygon of each
    triangle), every triangle counter-clockwise with three vertices.  Their union is
    each polygon exactly (the convex pieces of the vectorised growth)."""
    if count == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    polys = shapely.polygons(shapely.linearrings(points, indices=owner))
    parts, poly = shapely.get_parts(shapely.constrained_delaunay_triangles(polys),
                                    return_index=True)
    solid = shapely.area(parts) > 0
    parts = shapely.orient_polygons(parts[solid], exterior_cw=False)
    poly = poly[solid]
    coords, tri = shapely.get_coordinates(shapely.get_exterior_ring(parts), return_index=True)
    keep = np.r_[tri[1:] == tri[:-1], False]  # drop each ring's closing vertex
    return coords[keep], tri[keep], poly
