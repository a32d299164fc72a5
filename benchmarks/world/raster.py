"""Exact collision and clearance of convex shapes against an occupancy raster (the
judge's own; nothing of potplan's layers or checkers is used).

A grid map's blocked cells are closed squares ``[x0, x0 + s] x [y0, y0 + s]``.  A convex
polygon (a robot piece placed at a state, or the hull of a piece at both ends of a
translation, which is exactly the volume the piece sweeps) hits the raster when it meets
one of them, touching included (as fcl calls touching a collision).  The test walks the
polygon's rows of cells: in the horizontal slab of one row, the polygon's x-extent is
attained at one of its vertices inside the slab or where an edge crosses the slab's
bottom or top line (a convex set's section is an interval), and every cell of that row
between the extent's ends is asked.  The polygon is grown by ``eps`` (a millionth of a
micro-cell: 1e-12 of the map's size) in both axes before that, so rounding can only
call a free shape colliding, never the reverse: **conservative by at most eps**.

Memory is one byte a cell (a 8192^2 map: 64 MiB), against the fcl world of one box per
merged run of cells that the certifier built before (about 1.5 KB a box: a 4096^2
random map's two million boxes peaked at 3.2 GB).

Clearance (the distance from a placed polygon to the nearest blocked cell) searches
square rings of cells around the polygon's bounding box outwards, with the exact
polygon-to-square distance (the least vertex-to-edge distance of two disjoint convex
polygons), and stops once the ring is farther than the best distance found.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np


@numba.njit(cache=True)
def _floor_index(v, lo, cell, n):
    i = int(math.floor((v - lo) / cell))
    return min(max(i, 0), n - 1)


@numba.njit(cache=True)
def polygon_hits(blocked, xs, ys, ox, oy, cell, eps):
    """The convex polygon with vertices ``(xs[i], ys[i])`` (any order along its
    boundary; one or two vertices: a point or a segment), grown by ``eps``, meets a
    True cell of ``blocked[i, j]`` (column i from ``ox``, row j from ``oy``)."""
    nx, ny = blocked.shape
    n = xs.shape[0]
    xmin, xmax = xs.min() - eps, xs.max() + eps
    ymin, ymax = ys.min() - eps, ys.max() + eps
    if ymax < oy or ymin > oy + ny * cell or xmax < ox or xmin > ox + nx * cell:
        return False
    # the ungrown polygon against every cell grown by eps: the same pairs meet
    for j in range(_floor_index(ymin, oy, cell, ny), _floor_index(ymax, oy, cell, ny) + 1):
        ya, yb = oy + j * cell - eps, oy + (j + 1) * cell + eps  # the row's slab
        lo, hi = np.inf, -np.inf
        for k in range(n):
            if ya <= ys[k] <= yb:
                lo, hi = min(lo, xs[k]), max(hi, xs[k])
            m = k + 1 if k + 1 < n else 0
            y0, y1, x0, x1 = ys[k], ys[m], xs[k], xs[m]
            if y0 == y1:
                continue
            for yy in (ya, yb):
                if min(y0, y1) <= yy <= max(y0, y1):
                    x = x0 + (x1 - x0) * (yy - y0) / (y1 - y0)
                    lo, hi = min(lo, x), max(hi, x)
        if lo > hi or hi + eps < ox or lo - eps > ox + nx * cell:
            continue
        for i in range(_floor_index(lo - eps, ox, cell, nx),
                       _floor_index(hi + eps, ox, cell, nx) + 1):
            if blocked[i, j]:
                return True
    return False


@numba.njit(cache=True)
def _point_segment(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / den))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@numba.njit(cache=True)
def _polygon_square_distance(xs, ys, x0, y0, s):
    """Distance between a convex polygon and the square ``[x0, x0+s] x [y0, y0+s]``
    that it does not meet: the least distance of a vertex of one to an edge of the
    other."""
    n = xs.shape[0]
    qx = (x0, x0 + s, x0 + s, x0)
    qy = (y0, y0, y0 + s, y0 + s)
    best = np.inf
    for k in range(n):
        # the polygon's vertex to the square (a point outside a box: clamp)
        cx = min(max(xs[k], x0), x0 + s)
        cy = min(max(ys[k], y0), y0 + s)
        best = min(best, math.hypot(xs[k] - cx, ys[k] - cy))
        m = k + 1 if k + 1 < n else 0
        for c in range(4):
            best = min(best, _point_segment(qx[c], qy[c], xs[k], ys[k], xs[m], ys[m]))
    return best


@numba.njit(cache=True)
def polygon_clearance(blocked, xs, ys, ox, oy, cell, limit):
    """Distance from the convex polygon to the nearest True cell (0 when it meets one;
    ``inf`` when none lies within ``limit``): rings of cells around its bounding box,
    until the ring's inner edge is farther than the best distance."""
    nx, ny = blocked.shape
    i0 = _floor_index(xs.min(), ox, cell, nx)
    i1 = _floor_index(xs.max(), ox, cell, nx)
    j0 = _floor_index(ys.min(), oy, cell, ny)
    j1 = _floor_index(ys.max(), oy, cell, ny)
    best = np.inf
    r = 0
    while True:
        if (r - 1) * cell > min(best, limit):
            return best
        a0, a1, b0, b1 = i0 - r, i1 + r, j0 - r, j1 + r
        if a0 < 0 and b0 < 0 and a1 >= nx and b1 >= ny:
            return best
        for i in range(max(a0, 0), min(a1, nx - 1) + 1):
            edge_i = i == a0 or i == a1
            for j in range(max(b0, 0), min(b1, ny - 1) + 1):
                if not (edge_i or j == b0 or j == b1) or not blocked[i, j]:
                    continue
                best = min(best, _polygon_square_distance(xs, ys, ox + i * cell,
                                                          oy + j * cell, cell))
        r += 1


@numba.njit(cache=True)
def convex_hull_xy(px, py):
    """The convex hull of a few points, counter-clockwise (Andrew's monotone chain; a
    point or segment when they are collinear): arrays of x and y."""
    n = px.shape[0]
    order = np.argsort(px)  # then by (x, y) below
    xs, ys = px[order].copy(), py[order].copy()
    for i in range(1, n):  # insertion sort by (x, y): few points
        j = i
        while j > 0 and (xs[j - 1] > xs[j] or (xs[j - 1] == xs[j] and ys[j - 1] > ys[j])):
            xs[j - 1], xs[j] = xs[j], xs[j - 1]
            ys[j - 1], ys[j] = ys[j], ys[j - 1]
            j -= 1
    hx, hy = np.empty(2 * n + 1), np.empty(2 * n + 1)
    m = 0
    for sweep in range(2):
        lo = m
        for k in range(n):
            i = k if sweep == 0 else n - 1 - k
            while m >= lo + 2 and ((hx[m - 1] - hx[m - 2]) * (ys[i] - hy[m - 2])
                                   - (hy[m - 1] - hy[m - 2]) * (xs[i] - hx[m - 2])) <= 0:
                m -= 1
            hx[m], hy[m] = xs[i], ys[i]
            m += 1
        m -= 1  # the last point of one chain is the first of the next
    m = max(m, 1)
    return hx[:m].copy(), hy[:m].copy()


@numba.njit(cache=True)
def swept_hits(blocked, piece_x, piece_y, ax, ay, bx, by, ox, oy, cell, eps):
    """The convex piece translating from ``a`` to ``b`` (its swept area: the hull of
    the piece at both ends) meets a blocked cell."""
    n = piece_x.shape[0]
    px, py = np.empty(2 * n), np.empty(2 * n)
    px[:n], py[:n] = piece_x + ax, piece_y + ay
    px[n:], py[n:] = piece_x + bx, piece_y + by
    hx, hy = convex_hull_xy(px, py)
    return polygon_hits(blocked, hx, hy, ox, oy, cell, eps)


@numba.njit(cache=True)
def path_hits(blocked, piece_x, piece_y, states, ox, oy, cell, eps):
    """Index of the first segment of the polyline ``states`` (rows x, y) along which the
    convex piece, translating, meets a blocked cell; -1 if none does."""
    for k in range(states.shape[0] - 1):
        if swept_hits(blocked, piece_x, piece_y, states[k, 0], states[k, 1],
                      states[k + 1, 0], states[k + 1, 1], ox, oy, cell, eps):
            return k
    return -1


@numba.njit(cache=True)
def clearances(blocked, px, py, pstart, states, ox, oy, cell):
    """For each state, the distance from the robot's convex pieces translated there to
    the nearest blocked cell (0 when one meets it)."""
    out = np.empty(states.shape[0])
    for s in range(states.shape[0]):
        best = np.inf
        for k in range(pstart.shape[0] - 1):
            xs = px[pstart[k]:pstart[k + 1]] + states[s, 0]
            ys = py[pstart[k]:pstart[k + 1]] + states[s, 1]
            if polygon_hits(blocked, xs, ys, ox, oy, cell, 0.0):
                best = 0.0
                break
            best = min(best, polygon_clearance(blocked, xs, ys, ox, oy, cell, best))
        out[s] = best
    return out


@numba.njit(cache=True)
def states_hit(blocked, px, py, pstart, states, ox, oy, cell, eps):
    """For each state (x, y) of a translating robot whose convex pieces are ``px[pstart[k]:
    pstart[k + 1]]`` (and ``py``), whether one of its pieces meets a blocked cell."""
    out = np.zeros(states.shape[0], dtype=np.bool_)
    for s in range(states.shape[0]):
        for k in range(pstart.shape[0] - 1):
            xs = px[pstart[k]:pstart[k + 1]] + states[s, 0]
            ys = py[pstart[k]:pstart[k + 1]] + states[s, 1]
            if polygon_hits(blocked, xs, ys, ox, oy, cell, eps):
                out[s] = True
                break
    return out


_WARM = False


def warm_raster() -> None:
    """Compile (or load from numba's cache) every raster kernel once per process, so no
    planner's timed solve pays for it when its first state is checked (the runner calls
    this before forking, and every raster on construction)."""
    global _WARM
    if _WARM:
        return
    b = np.zeros((2, 2), dtype=np.bool_)
    b[1, 1] = True
    xs, ys = np.array([0.2, 0.8, 0.5]), np.array([0.2, 0.2, 0.8])
    polygon_hits(b, xs, ys, 0.0, 0.0, 1.0, 1e-12)
    polygon_clearance(b, xs, ys, 0.0, 0.0, 1.0, np.inf)
    starts = np.array([0, 3], dtype=np.int64)
    states_hit(b, xs, ys, starts, np.zeros((1, 2)), 0.0, 0.0, 1.0, 1e-12)
    clearances(b, xs, ys, starts, np.zeros((1, 2)), 0.0, 0.0, 1.0)
    swept_hits(b, xs, ys, 0.0, 0.0, 0.1, 0.1, 0.0, 0.0, 1.0, 1e-12)
    path_hits(b, xs, ys, np.zeros((2, 2)), 0.0, 0.0, 1.0, 1e-12)
    convex_hull_xy(xs, ys)
    _WARM = True


class OccupancyRaster:
    """A grid map's blocked cells as the judge tests them.

    Parameters
    ----------
    blocked : bool array ``[x, y]`` (column from the left, row from the bottom)
    origin : the lower left corner of cell (0, 0)
    cell : side of a cell

    Examples
    --------
    >>> b = np.zeros((4, 4), dtype=bool); b[2, 1] = True    # the cell [2, 3] x [1, 2]
    >>> r = OccupancyRaster(b, (0.0, 0.0), 1.0)
    >>> sq = np.array([[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]])
    >>> r.hits(sq + (1.5, 1.5)), r.hits(sq + (1.6, 1.5)), r.hits(np.vstack([sq + (0.5, 0.5),
    ...     sq + (3.5, 0.5)]))
    (False, True, False)
    >>> round(r.clearance(sq + (1.0, 1.5)), 6)
    0.6
    """

    def __init__(self, blocked, origin, cell: float):
        self.blocked = np.ascontiguousarray(blocked, dtype=np.bool_)
        self.ox, self.oy = float(origin[0]), float(origin[1])
        self.cell = float(cell)
        size = max(self.blocked.shape) * self.cell + abs(self.ox) + abs(self.oy)
        self.eps = 1e-12 * size
        self.any = bool(self.blocked.any())
        warm_raster()

    def hits(self, points) -> bool:
        """The convex hull of ``points`` (rows (x, y)) meets a blocked cell (grown by
        ``eps``)."""
        if not self.any:
            return False
        xs, ys = _hull_xy(points)
        return bool(polygon_hits(self.blocked, xs, ys, self.ox, self.oy, self.cell, self.eps))

    def hits_swept(self, piece, a, b) -> bool:
        """The convex ``piece`` (rows x, y about the reference point) translating from
        ``a`` to ``b`` meets a blocked cell (grown by ``eps``)."""
        if not self.any:
            return False
        p = np.asarray(piece, dtype=float)
        return bool(swept_hits(self.blocked, np.ascontiguousarray(p[:, 0]),
                               np.ascontiguousarray(p[:, 1]), float(a[0]), float(a[1]),
                               float(b[0]), float(b[1]), self.ox, self.oy, self.cell,
                               self.eps))

    def path_hits(self, piece, states) -> bool:
        """:meth:`hits_swept` along every segment of the polyline ``states`` (rows x, y),
        in one compiled call."""
        if not self.any:
            return False
        p = np.asarray(piece, dtype=float)
        pts = np.ascontiguousarray(np.asarray(states, dtype=float)[:, :2])
        return path_hits(self.blocked, np.ascontiguousarray(p[:, 0]),
                         np.ascontiguousarray(p[:, 1]), pts, self.ox, self.oy, self.cell,
                         self.eps) >= 0

    def clearance_many(self, pieces, states) -> np.ndarray:
        """:meth:`clearance` of the robot's convex ``pieces`` at each state (rows x, y)."""
        states = np.ascontiguousarray(np.asarray(states, dtype=float).reshape(-1, 2))
        if not self.any:
            return np.full(len(states), np.inf)
        px, py, pstart = _pieces_csr(pieces)
        return clearances(self.blocked, px, py, pstart, states, self.ox, self.oy, self.cell)

    def states_hit(self, pieces, states, grow: float = 0.0) -> np.ndarray:
        """Per state (rows x, y), whether the robot's convex ``pieces`` translated there
        meet a blocked cell grown by ``max(eps, grow)``."""
        states = np.ascontiguousarray(np.asarray(states, dtype=float).reshape(-1, 2))
        if not self.any:
            return np.zeros(len(states), dtype=bool)
        px, py, pstart = _pieces_csr(pieces)
        return states_hit(self.blocked, px, py, pstart, states, self.ox, self.oy, self.cell,
                          max(self.eps, float(grow)))

    def clearance(self, points, limit: float = np.inf) -> float:
        """Distance from the convex hull of ``points`` to the nearest blocked cell."""
        if not self.any:
            return math.inf
        xs, ys = _hull_xy(points)
        if polygon_hits(self.blocked, xs, ys, self.ox, self.oy, self.cell, 0.0):
            return 0.0
        return float(polygon_clearance(self.blocked, xs, ys, self.ox, self.oy, self.cell,
                                       float(limit)))


def _pieces_csr(pieces):
    """The hulls of the pieces as CSR arrays (x, y, start of each piece)."""
    hulls = [_hull_xy(p) for p in pieces]
    px = np.concatenate([h[0] for h in hulls])
    py = np.concatenate([h[1] for h in hulls])
    return px, py, np.cumsum([0] + [len(h[0]) for h in hulls]).astype(np.int64)


def _hull_xy(points) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the convex hull in boundary order (:func:`convex_hull_xy`)."""
    p = np.asarray(points, dtype=float)[:, :2]
    return convex_hull_xy(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]))


def static_batch_checker(scene, tol: float = 1e-9):
    """Exact, vectorised state tests of a 2D robot against a scene's static map, with
    ``states_free(points)`` (:class:`benchmarks.world.shapes.batch_state_checker`: the
    judge's own Minkowski sums of every obstacle, tested by GEOS, and the grid map's
    raster).  A state collides when the robot enters an obstacle by more than ``tol``:
    touching is free with the default (fcl calls it a collision, and so does the
    raster); a negative ``tol`` asks for a clearance of ``-tol``.  None for a 3D scene
    (its states are asked of fcl)."""
    if scene.dim != 2:
        return None
    from .scene import shape_polygon
    from .shapes import batch_state_checker

    obstacles = [np.asarray(shape_polygon(o).exterior.coords)[:-1] for o in scene.obstacles]
    raster = grid_raster(scene.grid) if scene.grid is not None else None
    return batch_state_checker(obstacles, scene.robot.points(), scene.workspace.min,
                               scene.workspace.max, tol=tol, raster=raster)


@functools.lru_cache(maxsize=4)
def grid_raster(grid) -> OccupancyRaster:
    """The raster of a scene's :class:`~benchmarks.world.scene.Grid` (its rows are top
    first: turned to ``[x, y]`` with y up), built once per grid and process (read only:
    a run's child inherits the runner's)."""
    return OccupancyRaster(grid.blocked()[::-1].T, grid.origin, grid.cell_size)
