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

from .geometry import convex_hull_2d, convex_hull_3d

OBSTACLE = np.int32(-1)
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
        s = np.sort(xs[:m])
        for p in range(0, m - 1, 2):
            _fill_span(arr, j, s[p], s[p + 1], pad, nx, value)
    return j1 - j0 + 1


def to_cell_coords(points, lo, resolution: float) -> np.ndarray:
    """World points to cell coordinates, snapping values within 1e-9 of an integer."""
    u = (np.asarray(points, dtype=float) - np.asarray(lo, dtype=float)) / resolution - 0.5
    r = np.round(u)
    return np.where(np.abs(u - r) <= _EPS, r, u)


def fill_polygon(pot: np.ndarray, polygon, lo, resolution: float, pad: int) -> None:
    """Fill a simple 2D polygon (world coordinates) into the padded potential array."""
    verts = to_cell_coords(np.asarray(polygon, dtype=float)[:, :2], lo, resolution)
    nx, ny = pot.shape[0] - 2 * pad, pot.shape[1] - 2 * pad
    fill_polygon_cells(pot, np.ascontiguousarray(verts), pad, nx, ny, OBSTACLE)


def cross_section(vertices: np.ndarray, faces: np.ndarray, z: float) -> np.ndarray:
    """Convex cross-section of a convex polyhedron with the plane ``z`` (2D points)."""
    pts = []
    edges = {tuple(sorted((int(f[i]), int(f[(i + 1) % 3])))) for f in faces for i in range(3)}
    for a, b in edges:
        za, zb = vertices[a, 2], vertices[b, 2]
        if za == z:
            pts.append(vertices[a, :2])
        if zb == z:
            pts.append(vertices[b, :2])
        if min(za, zb) < z < max(za, zb):
            t = (z - za) / (zb - za)
            pts.append(vertices[a, :2] + t * (vertices[b, :2] - vertices[a, :2]))
    if len(pts) < 3:
        return np.empty((0, 2))
    return convex_hull_2d(np.asarray(pts))


def fill_convex_3d(pot: np.ndarray, points, lo, resolution: float, pad: int) -> None:
    """Fill a convex 3D point set's hull layer by layer (one scan-line fill per layer)."""
    v, f = convex_hull_3d(points)
    cv = to_cell_coords(v, lo, resolution)
    nx, ny, nz = (s - 2 * pad for s in pot.shape)
    k0 = max(0, math.ceil(cv[:, 2].min() - _EPS))
    k1 = min(nz - 1, math.floor(cv[:, 2].max() + _EPS))
    for k in range(k0, k1 + 1):
        section = cross_section(cv, f, float(k))
        if len(section) >= 3:
            layer = pot[:, :, pad + k]
            fill_polygon_cells(layer, np.ascontiguousarray(section), pad, nx, ny, OBSTACLE)
