"""Scan-line fill of grown obstacles onto the grid (paper 6.2.2.4).

The paper's procedure, for each obstacle polygon and each scan line (a row of cell
centres):

1. find the intersections of the scan line with the polygon's edges;
2. sort them from left to right;
3. fill the cells between each pair (odd-even), giving them potential -1;
4. at a vertex lying on the scan line, count one intersection if the y values of the
   two edges meeting there increase or decrease monotonically, and two if the vertex is
   a local extremum.

Horizontal edges add no crossing of their own; a run of them along a scan line is
treated as one "vertex" whose neighbours decide the rule, and its cells are boundary
cells.  The fill is closed: a cell whose centre lies on the polygon's boundary is
filled too (the robot would touch the obstacle there).  In 3D each grown (convex)
obstacle is cut by the plane of every layer of cell centres and the cross-section is
filled as above, layer by layer.

Coordinates passed to the kernels are "cell coordinates": cell centres sit at integer
values, ``u = (x - lo) / h - 0.5``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .geometry import box_bounds, box_bounds_many, convex_hull_3d
from .potentials import OBSTACLE
from .ragged import _sort_xy

_EPS = 1e-9


@numba.njit(cache=True)
def _fill_span(arr, row, xl, xr, pad, nx, value):
    i0 = int(math.ceil(xl - _EPS))
    i1 = int(math.floor(xr + _EPS))
    if i0 < 0:
        i0 = 0
    if i1 > nx - 1:
        i1 = nx - 1
    for i in range(i0, i1 + 1):
        arr[pad + i, pad + row] = value


@numba.njit(cache=True)
def _sort_few(xs, m):
    """Sort ``xs[:m]`` in place: an insertion sort for the few crossings of a scan line
    (no array allocated per line), ``np.sort`` for many."""
    if m > 32:
        xs[:m] = np.sort(xs[:m])
        return
    for k in range(1, m):
        x = xs[k]
        i = k - 1
        while i >= 0 and xs[i] > x:
            xs[i + 1] = xs[i]
            i -= 1
        xs[i + 1] = x


@numba.njit(cache=True)
def fill_polygon_cells(arr, verts, pad, nx, ny, value):
    """Scan-line fill of one simple polygon (cell coordinates) into ``arr[x, y]``.

    ``arr`` is the padded 2D potential array; only inside cells are written.
    Returns the number of scan lines processed.
    """
    n = verts.shape[0]
    ymin = verts[0, 1]
    ymax = verts[0, 1]
    for k in range(n):
        ymin = min(ymin, verts[k, 1])
        ymax = max(ymax, verts[k, 1])
    j0 = max(0, int(math.ceil(ymin - _EPS)))
    j1 = min(ny - 1, int(math.floor(ymax + _EPS)))
    xs = np.empty(2 * n + 2)
    for j in range(j0, j1 + 1):
        y = float(j)
        m = 0
        # 1. crossings strictly between an edge's end points
        for k in range(n):
            ay = verts[k, 1]
            by = verts[(k + 1) % n, 1]
            if ay == by:
                continue
            if min(ay, by) < y < max(ay, by):
                ax = verts[k, 0]
                bx = verts[(k + 1) % n, 0]
                xs[m] = ax + (y - ay) * (bx - ax) / (by - ay)
                m += 1
        # 4. vertices on the scan line: once if monotone, twice at an extremum
        for k in range(n):
            if verts[k, 1] != y or verts[(k - 1) % n, 1] == y:
                continue  # not on the line, or inside a horizontal run started earlier
            last = k
            steps = 0
            while verts[(last + 1) % n, 1] == y and steps < n:
                last = (last + 1) % n
                steps += 1
            if steps >= n - 1:
                continue  # every vertex on the line: no area
            y_prev = verts[(k - 1) % n, 1]
            y_next = verts[(last + 1) % n, 1]
            if last != k:  # a horizontal run is boundary: filled whatever its parity
                _fill_span(arr, j, min(verts[k, 0], verts[last, 0]),
                           max(verts[k, 0], verts[last, 0]), pad, nx, value)
            if (y_prev - y) * (y_next - y) < 0:
                xs[m] = verts[k, 0]
                m += 1
            else:
                xs[m] = verts[k, 0]
                xs[m + 1] = verts[last, 0]
                m += 2
        # 2. sort left to right, 3. fill between pairs
        _sort_few(xs, m)
        for p in range(0, m - 1, 2):
            _fill_span(arr, j, xs[p], xs[p + 1], pad, nx, value)
    return j1 - j0 + 1


def to_cell_coords(points, lo, resolution: float) -> np.ndarray:
    """World points to cell coordinates, snapping values within 1e-9 of an integer."""
    u = (np.asarray(points, dtype=float) - np.asarray(lo, dtype=float)) / resolution - 0.5
    r = np.round(u)
    return np.where(np.abs(u - r) <= _EPS, r, u)


@numba.njit(cache=True)
def fill_polygons_cells(arr, verts, starts, pad, nx, ny, value):
    """:func:`fill_polygon_cells` for many polygons: rows ``starts[k]:starts[k+1]``."""
    for k in range(starts.shape[0] - 1):
        if starts[k + 1] - starts[k] >= 3:
            fill_polygon_cells(arr, verts[starts[k]:starts[k + 1]], pad, nx, ny, value)


def fill_polygons(pot: np.ndarray, polygons, lo, resolution: float, pad: int,
                  should_stop=None) -> None:
    """Fill many simple 2D polygons (world coordinates), 4096 a compiled call
    (:func:`fill_ragged`)."""
    polygons = [np.asarray(q, dtype=float)[:, :2] for q in polygons]
    if not polygons:
        return
    starts = np.r_[0, np.cumsum([len(q) for q in polygons])].astype(np.int64)
    fill_ragged(pot, np.concatenate(polygons), starts, lo, resolution, pad, should_stop)


def fill_ragged(pot: np.ndarray, vertices, starts, lo, resolution: float, pad: int,
                should_stop=None, chunk: int = 4096) -> None:
    """:func:`fill_polygons` of polygons given as one (N, 2) array of their vertices
    (world coordinates) and the (P + 1,) index of each one's first vertex: ``chunk``
    polygons a compiled call, ``should_stop()`` polled before each (TimeoutError)."""
    verts = np.ascontiguousarray(to_cell_coords(vertices[:, :2], lo, resolution))
    nx, ny = pot.shape[0] - 2 * pad, pot.shape[1] - 2 * pad
    for k in range(0, len(starts) - 1, chunk):
        if should_stop is not None and should_stop():
            raise TimeoutError("stopped while filling obstacles")
        fill_polygons_cells(pot, verts, starts[k:k + chunk + 1], pad, nx, ny, OBSTACLE)


def fill_polygon(pot: np.ndarray, polygon, lo, resolution: float, pad: int) -> None:
    """Fill a simple 2D polygon (world coordinates) into the padded potential array."""
    verts = to_cell_coords(np.asarray(polygon, dtype=float)[:, :2], lo, resolution)
    nx, ny = pot.shape[0] - 2 * pad, pot.shape[1] - 2 * pad
    fill_polygon_cells(pot, np.ascontiguousarray(verts), pad, nx, ny, OBSTACLE)


def _edges(faces: np.ndarray) -> np.ndarray:
    e = {tuple(sorted((int(f[i]), int(f[(i + 1) % 3])))) for f in faces for i in range(3)}
    return np.array(sorted(e), dtype=np.int64)


@numba.njit(cache=True)
def _section_points(v, edges, z, buf):
    m = 0
    for e in range(edges.shape[0]):
        a, b = edges[e, 0], edges[e, 1]
        za, zb = v[a, 2], v[b, 2]
        if za == z:
            buf[m, 0], buf[m, 1] = v[a, 0], v[a, 1]
            m += 1
        if zb == z:
            buf[m, 0], buf[m, 1] = v[b, 0], v[b, 1]
            m += 1
        if min(za, zb) < z < max(za, zb):
            t = (z - za) / (zb - za)
            buf[m, 0] = v[a, 0] + t * (v[b, 0] - v[a, 0])
            buf[m, 1] = v[a, 1] + t * (v[b, 1] - v[a, 1])
            m += 1
    return m


@numba.njit(cache=True)
def _hull_inplace(pts, m, out):
    """Andrew's monotone chain on pts[:m] (counter-clockwise into out); returns size."""
    _sort_xy(pts[:m])  # by (x, y): sections have few points (an insertion sort)
    k = 0
    for i in range(m):  # lower hull
        while k >= 2 and ((out[k - 1, 0] - out[k - 2, 0]) * (pts[i, 1] - out[k - 2, 1]) -
                          (out[k - 1, 1] - out[k - 2, 1]) * (pts[i, 0] - out[k - 2, 0])) <= 0:
            k -= 1
        out[k, 0], out[k, 1] = pts[i, 0], pts[i, 1]
        k += 1
    lower = k + 1
    for i in range(m - 2, -1, -1):  # upper hull
        while k >= lower and ((out[k - 1, 0] - out[k - 2, 0]) * (pts[i, 1] - out[k - 2, 1]) -
                              (out[k - 1, 1] - out[k - 2, 1]) * (pts[i, 0] - out[k - 2, 0])) <= 0:
            k -= 1
        out[k, 0], out[k, 1] = pts[i, 0], pts[i, 1]
        k += 1
    return k - 1


@numba.njit(cache=True)
def fill_convex_layers(pot, v, edges, k0, k1, pad, nx, ny, value):
    """Cut the convex polyhedron ``v`` (cell coordinates) at every layer k0..k1 and
    scan-line fill each convex cross-section into ``pot[x, y, z]``."""
    buf = np.empty((2 * edges.shape[0] + 1, 2))
    hull = np.empty((2 * edges.shape[0] + 2, 2))
    for k in range(k0, k1 + 1):
        m = _section_points(v, edges, float(k), buf)
        if m < 3:
            continue
        h = _hull_inplace(buf, m, hull)
        if h >= 3:
            fill_polygon_cells(pot[:, :, pad + k], hull[:h].copy(), pad, nx, ny, value)


def fill_box_3d(pot: np.ndarray, lo_box, hi_box, lo, resolution: float, pad: int) -> None:
    """Fill an axis-aligned box: the cells whose centre lies in it (closed, to 1e-9 of a
    cell, as the layer-by-layer fill of :func:`fill_convex_3d` marks them)."""
    fill_boxes_3d(pot, [lo_box], [hi_box], lo, resolution, pad)


def fill_boxes_3d(pot: np.ndarray, lo_boxes, hi_boxes, lo, resolution: float,
                  pad: int) -> None:
    """:func:`fill_box_3d` for many boxes (rows of ``lo_boxes``, ``hi_boxes``): the
    cells' index ranges computed for all boxes at once."""
    a = to_cell_coords(np.asarray(lo_boxes, dtype=float).reshape(-1, 3), lo, resolution)
    b = to_cell_coords(np.asarray(hi_boxes, dtype=float).reshape(-1, 3), lo, resolution)
    inner = np.array([s - 2 * pad for s in pot.shape])
    i0 = np.maximum(0, np.ceil(a - _EPS)).astype(np.int64) + pad
    i1 = np.minimum(inner - 1, np.floor(b + _EPS)).astype(np.int64) + pad + 1
    some = (i1 > i0).all(axis=1)
    for (x0, y0, z0), (x1, y1, z1) in zip(i0[some].tolist(), i1[some].tolist()):
        pot[x0:x1, y0:y1, z0:z1] = OBSTACLE


def fill_regions_3d(pot: np.ndarray, regions, lo, resolution: float, pad: int,
                    should_stop=None) -> None:
    """Fill many convex 3D point sets: the axis-aligned boxes among them at once
    (:func:`fill_boxes_3d`), any other one by :func:`fill_convex_3d`; ``should_stop()``
    is polled before each of those (raises TimeoutError)."""
    if not len(regions):
        return
    is_box, lo_b, hi_b = box_bounds_many(regions)
    fill_boxes_3d(pot, lo_b[is_box], hi_b[is_box], lo, resolution, pad)
    for i in np.flatnonzero(~is_box):
        if should_stop is not None and should_stop():
            raise TimeoutError("stopped while filling obstacles")
        fill_convex_3d(pot, regions[i], lo, resolution, pad)


def fill_convex_3d(pot: np.ndarray, points, lo, resolution: float, pad: int) -> None:
    """Fill a convex 3D point set's hull layer by layer (one scan-line fill per layer);
    an axis-aligned box directly (:func:`fill_box_3d`, the same cells)."""
    box = box_bounds(points)
    if box is not None:
        fill_box_3d(pot, *box, lo, resolution, pad)
        return
    v, f = convex_hull_3d(points)
    cv = np.ascontiguousarray(to_cell_coords(v, lo, resolution))
    nx, ny, nz = (s - 2 * pad for s in pot.shape)
    k0 = max(0, math.ceil(cv[:, 2].min() - _EPS))
    k1 = min(nz - 1, math.floor(cv[:, 2].max() + _EPS))
    if k1 >= k0:
        fill_convex_layers(pot, cv, _edges(f), k0, k1, pad, nx, ny, OBSTACLE)
