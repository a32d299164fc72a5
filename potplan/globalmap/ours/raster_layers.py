"""Occupancy-grid layers grown by raster operations: our extension of steps 2-4 for maps
given as cells, not in the paper.

The paper's inputs are polygons (6.2.1.1); a map given as an occupancy grid (a MovingAI
map, a ``grid:`` block) is a union of blocked cells.  Treated as polygons, each cell (or
merged rectangle) would be grown, hulled and scan-line filled on its own (6.2.2.2 to
6.2.2.4): thousands of tiny polygons.  On the planner's own grid the same steps are raster
operations, exact for a layer aligned with that grid:

- **Modify the obstacles (6.2.2.2)**: the Minkowski sum of the blocked cells with the
  reflected robot is the *dilation* of the layer by the robot's *footprint kernel*: the
  cell offsets ``d`` whose centre lies in the grown box of a blocked cell
  (:func:`footprint_kernel`), so a cell is marked exactly when its centre lies
  in (or on the boundary of) the true C-space obstacle, as the scan-line fill marks a
  polygon (tested cell for cell against the polygon pipeline).
- **Convex hull (6.2.2.3)**: not applied to a layer; its cells are already the exact
  obstacle, and hulling a grid map would close its corridors.  (Polygon obstacles are
  still hulled as the paper says.)
- **Scan-line fill (6.2.2.4)**: the dilated raster *is* the filled grid.

The exact check of segments (:class:`RasterChecker`) tests the region the robot sweeps
along a segment against the blocked cells' boxes (separating axes), as the polygon
checker does against the grown polygons.  A layer that is not
aligned with the planner's grid is handed to the polygon pipeline as its merged
rectangles instead (:meth:`OccupancyLayer.rectangles`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import shapely
import shapely.geometry.polygon

from ..geometry import convex_hull_2d
from ..grown import first_blocked

__all__ = ["AllCheckers", "OccupancyLayer", "RasterChecker", "footprint_kernel", "grow_layer",
           "mark_grown"]


@dataclass(frozen=True, eq=False)
class OccupancyLayer:
    """A 2D occupancy grid: ``blocked[i, j]`` is the cell ``[lo + (i, j) * cell,
    lo + (i + 1, j + 1) * cell]`` (first index along x, second along y)."""

    blocked: np.ndarray
    lo: tuple
    cell: float

    def __post_init__(self):
        b = np.ascontiguousarray(self.blocked, dtype=bool)  # rows in memory order: the
        if b.ndim != 2:  # growth and the checker read them so (a loader's view may not be)
            raise ValueError("an occupancy layer is a 2D boolean array")
        object.__setattr__(self, "blocked", b)
        object.__setattr__(self, "lo", (float(self.lo[0]), float(self.lo[1])))
        if not self.cell > 0:
            raise ValueError("an occupancy layer's cell size must be > 0")

    def aligned_with(self, lo, resolution: float) -> tuple[int, int] | None:
        """The layer's offset in cells on a grid at ``lo`` with cells of ``resolution``,
        or None when the cells do not coincide."""
        if abs(resolution - self.cell) > 1e-9 * self.cell:
            return None
        off = [(self.lo[k] - lo[k]) / self.cell for k in range(2)]
        if any(abs(o - round(o)) > 1e-6 for o in off):
            return None
        return int(round(off[0])), int(round(off[1]))

    def rectangles(self) -> list[np.ndarray]:
        """The blocked cells as few rectangles (runs along x, stacked along y): polygons
        for consumers that need them (range sensors, the visibility-graph reference)."""
        b = self.rectangle_bounds()
        corners = np.stack([b[:, [0, 1]], b[:, [2, 1]], b[:, [2, 3]], b[:, [0, 3]]], axis=1)
        return list(corners)

    def rectangle_bounds(self) -> np.ndarray:
        """:meth:`rectangles` as an (n, 4) array of ``(x0, y0, x1, y1)``."""
        b = self.blocked
        cells = []  # (i0, i1, j0, j1)
        open_runs: dict[tuple[int, int], int] = {}  # run along x -> its first row
        for j in range(b.shape[1] + 1):
            runs = set(_runs(b[:, j])) if j < b.shape[1] else set()
            for run in [r for r in open_runs if r not in runs]:
                cells.append((run[0], run[1], open_runs.pop(run), j))
            for run in runs:
                open_runs.setdefault(run, j)
        c = np.asarray(cells, dtype=float).reshape(-1, 4)
        x0, y0, h = self.lo[0], self.lo[1], self.cell
        return np.c_[x0 + c[:, 0] * h, y0 + c[:, 2] * h, x0 + c[:, 1] * h, y0 + c[:, 3] * h]


def _runs(column: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index runs of True values."""
    padded = np.concatenate([[False], column, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def footprint_kernel(robot, cell: float) -> np.ndarray:
    """Offsets ``(di, dj)`` (in cells) of the cells whose *centre* lies in (or on) the
    of a blocked cell's C-space obstacle, the cell box grown by the reflected robot
    ``-R`` (6.2.2.2): the same cells the scan-line fill (6.2.2.4) marks for that
    obstacle as a polygon."""
    pts = -np.asarray(robot, dtype=float)[:, :2]
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * cell / 2
    cspace = shapely.MultiPoint((pts[:, None, :] + corners[None, :, :]).reshape(-1, 2))
    cspace = cspace.convex_hull  # box (+) -R (of the robot's hull: a superset if concave)
    minx, miny, maxx, maxy = cspace.bounds
    ri = range(math.floor(minx / cell) - 1, math.ceil(maxx / cell) + 2)
    rj = range(math.floor(miny / cell) - 1, math.ceil(maxy / cell) + 2)
    cand = np.array([(i, j) for i in ri for j in rj], dtype=np.int64)
    inside = shapely.contains_xy(cspace.buffer(1e-9 * cell), cand[:, 0] * cell,
                                 cand[:, 1] * cell)
    return cand[inside]


@numba.njit(cache=True, inline="always")
def _select_row(out, hit, value):
    """``out[j] = value`` where ``hit[j] > 0`` (a select: no branch per cell)."""
    for j in range(out.shape[0]):
        out[j] = value if hit[j] > 0 else out[j]


@numba.njit(cache=True)
def _dilate_rows(src, out, dj, lo, hi, pad, value):
    """``out[t + pad, j + pad] = value`` where ``any(src[t - hi .. t - lo, j - dj])``
    for some kernel row ``(dj[r], lo[r], hi[r])``, other cells left as they are: a count
    per column of the blocked cells in the window of rows, slid along the first axis (a
    row enters, one leaves), so every pass reads and writes whole rows in memory order
    (and the writes are selects, not branches)."""
    nx, ny = src.shape
    count = np.zeros(ny, dtype=np.int32)
    for r in range(dj.shape[0]):
        d, a, b = dj[r], lo[r], hi[r]
        j0, j1 = max(0, d), min(ny, ny + d)  # out[t, j] reads src[., j - d]
        if j1 <= j0:
            continue  # the offset moves every cell off the grid (and slices must not wrap)
        if a == b:  # one offset: a shifted copy
            for t in range(max(0, a), min(nx, nx + a)):
                _select_row(out[t + pad, j0 + pad:j1 + pad], src[t - a, j0 - d:j1 - d], value)
            continue
        count[:] = 0
        for t in range(min(0, a), nx):
            if 0 <= t - a < nx:
                for j in range(ny):
                    count[j] += src[t - a, j]
            if 0 <= t - b - 1 < nx:
                for j in range(ny):
                    count[j] -= src[t - b - 1, j]
            if t >= 0:
                _select_row(out[t + pad, j0 + pad:j1 + pad], count[j0 - d:j1 - d], value)


def _kernel_rows(kernel: np.ndarray):
    """The kernel's offsets as runs along the first axis, per offset along the second:
    arrays (dj, lo, hi)."""
    rows_dj, rows_lo, rows_hi = [], [], []
    first = int(kernel[:, 0].min())
    for dj in np.unique(kernel[:, 1]):
        row = np.zeros(int(kernel[:, 0].max()) - first + 1, dtype=bool)
        row[kernel[kernel[:, 1] == dj, 0] - first] = True
        for a, b in _runs(row):  # half-open runs of the row's offsets
            rows_dj.append(dj)
            rows_lo.append(a + first)
            rows_hi.append(b - 1 + first)
    return (np.array(rows_dj, dtype=np.int64), np.array(rows_lo, dtype=np.int64),
            np.array(rows_hi, dtype=np.int64))


def grow_layer(blocked: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """The dilation of ``blocked`` (bool [i, j]) by ``kernel`` offsets: ``out[c]`` when
    ``c - d`` is blocked for some ``d`` in the kernel."""
    out = np.zeros(blocked.shape, dtype=np.bool_)
    mark_grown(out, blocked, kernel, 0, True)
    return out


def mark_grown(grid: np.ndarray, blocked: np.ndarray, kernel: np.ndarray, pad: int,
               value) -> None:
    """``grid[c + pad] = value`` on :func:`grow_layer`'s cells, without the grown layer
    itself (a padded potential grid's obstacles written in the dilation's pass)."""
    if len(kernel) == 0:
        return
    src = np.ascontiguousarray(blocked, dtype=bool).view(np.uint8)  # no copy if it is
    _dilate_rows(src, grid, *_kernel_rows(kernel), pad, grid.dtype.type(value))


@numba.njit(cache=True)
def _edge_planes(poly):
    """Unit outward normals of a ccw convex polygon's edges and their offsets ``n.v``
    (a repeated vertex gets an offset of infinity: it separates nothing)."""
    m = poly.shape[0]
    normals = np.zeros((m, 2))
    edge = np.zeros(m)
    for e in range(m):
        ax, ay = poly[e, 0], poly[e, 1]
        bx, by = poly[(e + 1) % m, 0], poly[(e + 1) % m, 1]
        nxv, nyv = by - ay, ax - bx  # outward normal of a ccw edge
        norm = math.sqrt(nxv * nxv + nyv * nyv)
        if norm > 0.0:
            normals[e, 0], normals[e, 1] = nxv / norm, nyv / norm
            edge[e] = normals[e, 0] * ax + normals[e, 1] * ay
        else:
            edge[e] = np.inf
    return normals, edge


@numba.njit(cache=True)
def _cells_hit(blocked, x0, y0, h, normals, edge, box, qx, qy, tol):
    """The convex polygon of ``normals``/``edge`` and bounding ``box`` (lo x, hi x, lo y,
    hi y), translated by ``(qx, qy)``, overlaps some blocked cell's box by more than
    ``tol`` on every separating axis (the box's axes, then the polygon's normals)."""
    nx, ny = blocked.shape
    pminx, pmaxx, pminy, pmaxy = box[0] + qx, box[1] + qx, box[2] + qy, box[3] + qy
    i0 = max(0, int(math.floor((pminx - x0) / h)))
    i1 = min(nx - 1, int(math.floor((pmaxx - x0) / h)))
    j0 = max(0, int(math.floor((pminy - y0) / h)))
    j1 = min(ny - 1, int(math.floor((pmaxy - y0) / h)))
    for i in range(i0, i1 + 1):
        cx0, cx1 = x0 + i * h, x0 + (i + 1) * h
        if cx1 <= pminx + tol or cx0 >= pmaxx - tol:
            continue
        for j in range(j0, j1 + 1):
            if not blocked[i, j]:
                continue
            cy0, cy1 = y0 + j * h, y0 + (j + 1) * h
            if cy1 <= pminy + tol or cy0 >= pmaxy - tol:
                continue
            separated = False
            for e in range(normals.shape[0]):
                nxv, nyv = normals[e, 0], normals[e, 1]
                low = min(nxv * cx0, nxv * cx1) + min(nyv * cy0, nyv * cy1)
                if low >= edge[e] + nxv * qx + nyv * qy - tol:
                    separated = True
                    break
            if not separated:
                return True
    return False


@numba.njit(cache=True)
def _bounds(poly):
    return np.array([poly[:, 0].min(), poly[:, 0].max(), poly[:, 1].min(), poly[:, 1].max()])


@numba.njit(cache=True)
def _hits(blocked, x0, y0, h, poly, tol):
    """Some blocked cell's box and the convex polygon ``poly`` (ccw) overlap by more than
    ``tol`` on every separating axis (the axes and the polygon's edge normals)."""
    normals, edge = _edge_planes(poly)
    return _cells_hit(blocked, x0, y0, h, normals, edge, _bounds(poly), 0.0, 0.0, tol)


@numba.njit(cache=True)
def _states_free(blocked, x0, y0, bx0, by0, bx1, by1, h, hull, points, tol):
    """The convex robot ``hull`` (ccw, around the reference point) placed at each point
    overlaps no blocked cell by more than ``tol`` (its planes computed once)."""
    normals, edge = _edge_planes(hull)
    box = _bounds(hull)
    out = np.empty(points.shape[0], dtype=np.bool_)
    for p in range(points.shape[0]):
        qx, qy = points[p, 0], points[p, 1]
        inside = bx0 - 1e-12 <= qx <= bx1 + 1e-12 and by0 - 1e-12 <= qy <= by1 + 1e-12
        out[p] = inside and not _cells_hit(blocked, x0, y0, h, normals, edge, box, qx, qy,
                                           tol)
    return out


class RasterChecker:
    """Exact state and segment tests of the robot against the blocked cells of a layer
    on the planner's grid: the region the (convex hull of the) robot sweeps along the
    segment, hull(R + a, R + b), must not overlap any blocked cell's box by more than
    ``tol`` (touching is free, as for :class:`potplan.globalmap.grown.GeometryChecker`).
    Positions outside the raster's extent are refused."""

    def __init__(self, blocked: np.ndarray, lo, cell: float, robot, tol: float = 1e-9,
                 bounded: bool = True):
        self.blocked = np.ascontiguousarray(blocked, dtype=np.bool_)
        self.lo = (float(lo[0]), float(lo[1]))
        self.hi = (self.lo[0] + cell * blocked.shape[0], self.lo[1] + cell * blocked.shape[1])
        # unbounded: outside the raster there is nothing blocked (bounds checked elsewhere)
        self._box = (self.lo + self.hi) if bounded else (-np.inf, -np.inf, np.inf, np.inf)
        self.cell, self.tol = float(cell), float(tol)
        self.robot = np.asarray(robot, dtype=float)[:, :2]
        self._hull = np.ascontiguousarray(convex_hull_2d(self.robot))  # ccw
        self.segment_checks = 0

    def state_free(self, q) -> bool:
        return self.segment_free(q, q)

    def states_free(self, points) -> np.ndarray:
        """:meth:`state_free` for every row of ``points`` (n, 2), in one compiled call."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
        return _states_free(self.blocked, self.lo[0], self.lo[1], *self._box, self.cell,
                            self._hull, pts, self.tol)

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        return not _segment_blocked(self.blocked, self.lo[0], self.lo[1], self.cell,
                                    self._hull, self._box, float(a[0]), float(a[1]),
                                    float(b[0]), float(b[1]), self.tol)

    def first_blocked(self, a, b) -> int:
        """The first ``k`` whose segment ``a[k] -> b[k]`` is not free (-1: all are free),
        in one compiled call; counted as the segment checks made one by one up to it."""
        a, b = (np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, 2)) for x in (a, b))
        k = _first_blocked(self.blocked, self.lo[0], self.lo[1], self.cell, self._hull,
                           self._box, a, b, self.tol)
        self.segment_checks += len(a) if k < 0 else k + 1
        return k


@numba.njit(cache=True)
def _segment_blocked(blocked, x0, y0, h, hull, box, ax, ay, bx, by, tol):
    """Not :meth:`RasterChecker.segment_free`: an end outside the box ``(x0, y0, x1,
    y1)`` (1e-12 slack), or the swept robot overlaps a blocked cell."""
    for qx, qy in ((ax, ay), (bx, by)):
        if not (box[0] - 1e-12 <= qx <= box[2] + 1e-12 and
                box[1] - 1e-12 <= qy <= box[3] + 1e-12):
            return True
    return _swept_hits(blocked, x0, y0, h, hull, ax, ay, bx, by, tol)


@numba.njit(cache=True)
def _first_blocked(blocked, x0, y0, h, hull, box, a, b, tol):
    """The first segment ``a[k] -> b[k]`` :func:`_segment_blocked` (-1: none)."""
    for k in range(a.shape[0]):
        if _segment_blocked(blocked, x0, y0, h, hull, box, a[k, 0], a[k, 1], b[k, 0],
                            b[k, 1], tol):
            return k
    return -1


@numba.njit(cache=True)
def _swept_hits(blocked, x0, y0, h, hull, ax, ay, bx, by, tol):
    """The region the convex ``hull`` sweeps from ``a`` to ``b``, hull(R + a, R + b),
    overlaps a blocked cell (the hull of the 2m translated vertices by a monotone chain,
    then :func:`_hits`)."""
    m = hull.shape[0]
    pts = np.empty((2 * m, 2))
    for k in range(m):
        pts[k, 0], pts[k, 1] = hull[k, 0] + ax, hull[k, 1] + ay
        pts[m + k, 0], pts[m + k, 1] = hull[k, 0] + bx, hull[k, 1] + by
    by_y = np.argsort(pts[:, 1])
    srt = pts[by_y[np.argsort(pts[by_y, 0], kind="mergesort")]]  # by x, then y
    out = np.empty((4 * m + 1, 2))
    n = 0
    for i in range(2 * m):  # lower hull
        while n >= 2 and _turn(out[n - 2], out[n - 1], srt[i]) <= 0:
            n -= 1
        out[n] = srt[i]
        n += 1
    t = n + 1
    for i in range(2 * m - 2, -1, -1):  # upper hull
        while n >= t and _turn(out[n - 2], out[n - 1], srt[i]) <= 0:
            n -= 1
        out[n] = srt[i]
        n += 1
    n -= 1
    if n < 3:  # no area (a robot without area): its bounding box, conservatively
        lo_x, hi_x = pts[:, 0].min() - 1e-12, pts[:, 0].max() + 1e-12
        lo_y, hi_y = pts[:, 1].min() - 1e-12, pts[:, 1].max() + 1e-12
        box = np.array([[lo_x, lo_y], [hi_x, lo_y], [hi_x, hi_y], [lo_x, hi_y]])
        return _hits(blocked, x0, y0, h, box, tol)
    return _hits(blocked, x0, y0, h, out[:n].copy(), tol)


@numba.njit(cache=True)
def _turn(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


class AllCheckers:
    """Free only where every checker says free (polygon pieces and raster layers)."""

    def __init__(self, checkers):
        self.checkers = list(checkers)
        self.segment_checks = 0

    def state_free(self, q) -> bool:
        return self.segment_free(q, q)

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        return all(c.segment_free(a, b) for c in self.checkers)

    def first_blocked(self, a, b) -> int:
        """The first ``k`` whose segment ``a[k] -> b[k]`` some checker finds not free
        (-1: none), one batch call per checker (each over the segments before the
        earliest failure found so far); counted as the checks made one by one up to it."""
        n = first = len(a)
        for c in self.checkers:
            k = first_blocked(c, a[:first], b[:first])
            if k >= 0:
                first = k
        self.segment_checks += n if first == n else first + 1
        return -1 if first == n else first

    def states_free(self, points) -> np.ndarray:
        """:meth:`state_free` for every row of ``points``, one batch call per checker."""
        pts = np.asarray(points, dtype=float)
        out = np.ones(len(pts), dtype=bool)
        for c in self.checkers:
            out &= c.states_free(pts)
        return out
